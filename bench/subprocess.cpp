#include "subprocess.hpp"

#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace clshade::bench {

std::string shell_word(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::pair<std::string, int> run_command(const std::string& command) {
  FILE* p = popen(command.c_str(), "r");
  if (!p) throw std::runtime_error(std::string("popen failed: ") + std::strerror(errno));
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  return {out, status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

void write_file(const std::string& path, const void* data, std::size_t bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string tail_of_file(const std::string& path, std::size_t max_chars) {
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text.size() > max_chars ? "..." + text.substr(text.size() - max_chars) : text;
}

std::vector<double> doubles(const nlohmann::json& j, const char* key) {
  std::vector<double> v;
  for (const nlohmann::json& x : j.at(key)) v.push_back(x.get<double>());
  return v;
}

nlohmann::json run_json_script(const std::string& command, const std::string& err_path,
                               const std::string& script) {
  const auto [out, rc] = run_command(command + " 2>" + shell_word(err_path));
  if (rc != 0)
    throw std::runtime_error(script + " exited with " + std::to_string(rc) + ": " +
                             tail_of_file(err_path, 600));
  std::string last = out;
  while (!last.empty() && last.back() == '\n') last.pop_back();
  if (const auto nl = last.rfind('\n'); nl != std::string::npos) last = last.substr(nl + 1);
  try {
    return nlohmann::json::parse(last);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(script + " printed no JSON (" + std::string(e.what()) +
                             "): " + out.substr(0, 300));
  }
}

}  // namespace clshade::bench
