// The documentation against the code it quotes: every example that README.md and docs/API.md
// show is an examples/*.cpp file, verbatim (those files are built and run as tests), and no
// document repeats a section.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string source(const std::string& relative) {
  return read_file(std::string(CLSHADE_SOURCE_DIR) + "/" + relative);
}

// The code blocks that follow an "<!-- example: examples/NAME.cpp -->" line, by file name.
std::multimap<std::string, std::string> quoted_examples(const std::string& markdown) {
  std::multimap<std::string, std::string> quotes;
  const std::string marker = "<!-- example: ";
  for (std::size_t at = markdown.find(marker); at != std::string::npos;
       at = markdown.find(marker, at + 1)) {
    const std::size_t name_end = markdown.find(" -->", at);
    const std::string name = markdown.substr(at + marker.size(), name_end - at - marker.size());
    const std::size_t open = markdown.find("```cpp\n", name_end);
    const std::size_t close = markdown.find("\n```\n", open);
    EXPECT_NE(open, std::string::npos) << name << ": no ```cpp block after the marker";
    EXPECT_EQ(markdown.find_first_not_of(" \n", name_end + 4), open)
        << name << ": the marker is not followed by its code block";
    if (open == std::string::npos || close == std::string::npos) continue;
    quotes.emplace(name, markdown.substr(open + 7, close - open - 6));
  }
  return quotes;
}

TEST(Docs, EveryQuotedExampleIsItsFileVerbatimAndEveryExampleIsQuoted) {
  std::set<std::string> quoted;
  for (const char* doc : {"README.md", "docs/API.md"}) {
    const auto quotes = quoted_examples(source(doc));
    EXPECT_FALSE(quotes.empty()) << doc << " quotes no example";
    for (const auto& [name, code] : quotes) {
      EXPECT_EQ(code, source(name)) << doc << " quotes " << name << " other than it is";
      quoted.insert(name);
    }
  }
  EXPECT_EQ(quoted.count("examples/quickstart.cpp"), 1u) << "the README's example";
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(CLSHADE_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".cpp") continue;
    const std::string name = "examples/" + entry.path().filename().string();
    EXPECT_EQ(quoted.count(name), 1u) << name << " is quoted in no document";
  }
}

TEST(Docs, NoDocumentRepeatsASection) {
  std::vector<std::string> docs = {"README.md"};
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(CLSHADE_SOURCE_DIR) + "/docs"))
    if (entry.path().extension() == ".md")
      docs.push_back("docs/" + entry.path().filename().string());
  for (const std::string& doc : docs) {
    std::istringstream lines(source(doc));
    std::set<std::string> sections;
    bool in_code = false;
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("```", 0) == 0) in_code = !in_code;
      if (in_code || line.rfind("## ", 0) != 0) continue;
      EXPECT_TRUE(sections.insert(line).second) << doc << " has the section '" << line << "' twice";
    }
  }
}

}  // namespace
