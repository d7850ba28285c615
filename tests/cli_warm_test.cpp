// `clshade warm` end to end: it fills the on-disk program cache for a scene, a following run
// finds every program there, `clshade shade` uses the same entries, and usage and cache
// failures get their exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "clshade/clshade.hpp"
#include "clshade/demo.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

namespace fs = std::filesystem;

using test::CliRun;

std::vector<fs::path> files_in(const std::string& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Each precision and storage warms three programs: the scene's kernel, and the general and
// validation kernels it shares with every scene (Shader::prepare).
constexpr std::size_t kFilesPerMode = 3;

// The entry among `files` that holds the scene's own program (kernels/shade.cl).
fs::path scene_entry(const std::vector<fs::path>& files) {
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (contains(text, "\nentry: shade.cl\n")) return f;
  }
  ADD_FAILURE() << "no entry holds shade.cl";
  return files.empty() ? fs::path() : files[0];
}

// A scene file and a cache directory of the test's own; `env` points the tool at the cache.
struct WarmSetup {
  test::TempDir dir;
  std::string scene = dir.file("scene.json");
  std::string cache = dir.file("cache");
  std::string env = "CLSHADE_CACHE_DIR=" + cache;
  WarmSetup() { std::ofstream(scene) << scene_to_json(embedded_scene("default").desc()); }
};

TEST(CliWarm, BuildsThenAFollowingRunReportsACacheHit) {
  WarmSetup s;
  CliRun first = test::run_cli("warm --scene " + s.scene, s.env);
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_TRUE(contains(first.output, "cache:   " + s.cache)) << first.output;
  EXPECT_TRUE(contains(first.output, "precise/auto")) << first.output;
  EXPECT_TRUE(contains(first.output, "built from source")) << first.output;
  EXPECT_TRUE(contains(first.output, "stored in")) << first.output;
  EXPECT_TRUE(contains(first.output, "warm: 1 programs, 1 built, 0 cache hits")) << first.output;
  const auto entries = files_in(s.cache);
  ASSERT_EQ(entries.size(), kFilesPerMode);
  for (const auto& e : entries) EXPECT_EQ(e.extension(), ".clprog");

  CliRun second = test::run_cli("warm --scene " + s.scene, s.env);
  ASSERT_EQ(second.code, 0) << second.output;
  EXPECT_TRUE(contains(second.output, "cache hit (disk)")) << second.output;
  EXPECT_FALSE(contains(second.output, "built from source")) << second.output;
  EXPECT_TRUE(contains(second.output, "warm: 1 programs, 0 built, 1 cache hits")) << second.output;
  EXPECT_EQ(files_in(s.cache), entries);
}

TEST(CliWarm, ShadeLoadsTheProgramWarmStored) {
  WarmSetup s;
  ASSERT_EQ(test::run_cli("warm --scene " + s.scene, s.env).code, 0);
  const auto entries = files_in(s.cache);
  ASSERT_EQ(entries.size(), kFilesPerMode);
  std::vector<fs::file_time_type> stamps;
  for (const auto& e : entries) stamps.push_back(fs::last_write_time(e));
  GBuffer g = render_demo_gbuffer(24, 16, embedded_scene("default").eye());
  const std::string gbuffer = s.dir.file("g.exr");
  save_gbuffer_exr(gbuffer, g);
  CliRun shade = test::run_cli(
      "shade --scene " + s.scene + " --gbuffer " + gbuffer + " --out " + s.dir.file("o.exr"),
      s.env);
  ASSERT_EQ(shade.code, 0) << shade.output;
  // A program of another key would have been built and stored beside it.
  EXPECT_EQ(files_in(s.cache), entries);
  for (std::size_t i = 0; i < entries.size(); ++i)
    EXPECT_EQ(fs::last_write_time(entries[i]), stamps[i]) << entries[i];
}

TEST(CliWarm, AllPrecisionsGiveOneProgramEach) {
  WarmSetup s;
  const bool fp64 = Context().device().has_fp64;
  const std::size_t n = fp64 ? 3 : 2;
  CliRun all = test::run_cli("warm --scene " + s.scene + " --precision all", s.env);
  ASSERT_EQ(all.code, 0) << all.output;
  const std::string summary = "warm: " + std::to_string(n) + " programs, ";
  EXPECT_TRUE(contains(all.output, summary + std::to_string(n) + " built, 0 cache hits"))
      << all.output;
  for (const char* p : {"precise/auto", "fast/auto"}) EXPECT_TRUE(contains(all.output, p));
  EXPECT_EQ(contains(all.output, "reference/auto"), fp64) << all.output;
  EXPECT_EQ(files_in(s.cache).size(), kFilesPerMode * n);

  // Half storage is a program of its own for each float precision, and never 'reference'.
  CliRun half = test::run_cli("warm --scene " + s.scene + " --precision all --half", s.env);
  ASSERT_EQ(half.code, 0) << half.output;
  EXPECT_TRUE(contains(half.output, "warm: 2 programs, 2 built, 0 cache hits")) << half.output;
  EXPECT_TRUE(contains(half.output, "precise/auto+half")) << half.output;
  EXPECT_FALSE(contains(half.output, "reference")) << half.output;
  EXPECT_EQ(files_in(s.cache).size(), kFilesPerMode * (n + 2));

  CliRun again = test::run_cli("warm --scene " + s.scene + " --precision fast --half", s.env);
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_TRUE(contains(again.output, "warm: 1 programs, 0 built, 1 cache hits")) << again.output;
}

TEST(CliWarm, AnInvalidEntryIsRebuiltAndReplaced) {
  WarmSetup s;
  ASSERT_EQ(test::run_cli("warm --scene " + s.scene, s.env).code, 0);
  const auto entries = files_in(s.cache);
  ASSERT_EQ(entries.size(), kFilesPerMode);
  std::ofstream(scene_entry(entries), std::ios::trunc) << "not a program";
  CliRun r = test::run_cli("warm --scene " + s.scene, s.env);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "(the cache entry was invalid)")) << r.output;
  EXPECT_TRUE(contains(r.output, "warm: 1 programs, 1 built, 0 cache hits")) << r.output;
  CliRun after = test::run_cli("warm --scene " + s.scene, s.env);
  EXPECT_TRUE(contains(after.output, "warm: 1 programs, 0 built, 1 cache hits")) << after.output;
}

TEST(CliWarm, TwoProcessesWarmingTogetherLeaveValidEntries) {
  WarmSetup s;
  const std::string warm = s.env + " " + CLSHADE_CLI_PATH + " warm --scene " + s.scene +
                           " --precision all >/dev/null 2>&1";
  std::string out;
  const int code = test::run_command(
      "sh -c '(" + warm + ") & a=$!; (" + warm + ") & b=$!; wait $a && wait $b'", &out);
  ASSERT_EQ(code, 0) << out;
  const std::size_t n = Context().device().has_fp64 ? 3 : 2;
  const auto entries = files_in(s.cache);
  EXPECT_EQ(entries.size(), kFilesPerMode * n) << "temporary files left behind, or entries missing";
  for (const auto& e : entries) EXPECT_EQ(e.extension(), ".clprog") << e;
  CliRun after = test::run_cli("warm --scene " + s.scene + " --precision all", s.env);
  ASSERT_EQ(after.code, 0) << after.output;
  EXPECT_TRUE(contains(after.output, "0 built, " + std::to_string(n) + " cache hits"))
      << after.output;
}

TEST(CliWarm, OffBuildsButWritesNothing) {
  WarmSetup s;
  const std::string home = s.dir.file("home");
  const std::string env =
      "CLSHADE_CACHE_DIR=off XDG_CACHE_HOME=" + s.dir.file("xdg") + " HOME=" + home;
  CliRun r = test::run_cli("warm --scene " + s.scene, env);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "cache:   off (CLSHADE_CACHE_DIR=off)")) << r.output;
  EXPECT_TRUE(contains(r.output, "warm: 1 programs, 1 built, 0 cache hits")) << r.output;
  // PoCL keeps its own cache under HOME; nothing of clshade's may appear.
  for (const auto& f : files_in(s.dir.path()))
    EXPECT_EQ(f.string().find(".clprog"), std::string::npos) << f;
  EXPECT_FALSE(fs::exists(s.dir.file("xdg/clshade")));
  EXPECT_FALSE(fs::exists(home + "/.cache/clshade"));
}

TEST(CliWarm, AnUnwritableCacheIsARuntimeFailure) {
  WarmSetup s;
  std::ofstream(s.dir.file("file")) << "x";
  CliRun r =
      test::run_cli("warm --scene " + s.scene, "CLSHADE_CACHE_DIR=" + s.dir.file("file/cache"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "built from source")) << r.output;
  EXPECT_TRUE(contains(r.output, "NOT stored")) << r.output;
  EXPECT_TRUE(contains(r.output, "could not be stored in")) << r.output;
  // One warning line from the library, however many programs failed.
  CliRun all = test::run_cli("warm --scene " + s.scene + " --precision all",
                             "CLSHADE_CACHE_DIR=" + s.dir.file("file/cache"));
  EXPECT_EQ(all.code, 1) << all.output;
  std::size_t warnings = 0;
  for (std::size_t at = 0; (at = all.output.find("clshade: warning:", at)) != std::string::npos;
       ++at)
    ++warnings;
  EXPECT_EQ(warnings, 1u) << all.output;
}

TEST(CliWarm, BadUsageAndBadInputExitWith2) {
  WarmSetup s;
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"warm", "--scene is required"},
      {"warm --scene " + s.scene + " --precision medium", "medium"},
      {"warm --scene " + s.scene + " --precision medium", "(or 'all' for --precision)"},
      {"warm --scene " + s.scene + " --shape round", "round"},
      {"warm --scene " + s.scene + " --precision reference --half", "--half"},
      {"warm --scene " + s.scene + " --out x.png", "unknown option '--out'"},
      {"warm --scene " + s.dir.file("missing.json"), "missing.json"},
  };
  for (const Case& c : cases) {
    CliRun r = test::run_cli(c.args, s.env);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << c.args << "\n" << r.output;
  }
  // Each message offers what its own option takes.
  EXPECT_FALSE(contains(test::run_cli("warm --scene " + s.scene + " --shape round", s.env).output,
                        "--precision"));
  EXPECT_TRUE(files_in(s.cache).empty());
}

TEST(CliWarm, HelpDescribesTheCommandAndTheCacheSettings) {
  CliRun r = test::run_cli("warm --help");
  EXPECT_EQ(r.code, 0);
  for (const char* part : {"usage: clshade warm --scene", "--precision", "all", "--half",
                           "CLSHADE_CACHE_DIR=off", "XDG_CACHE_HOME"})
    EXPECT_TRUE(contains(r.output, part)) << part << "\n" << r.output;
  CliRun top = test::run_cli("--help");
  EXPECT_TRUE(contains(top.output, "  warm ")) << top.output;
}

}  // namespace
}  // namespace clshade
