// Specialise::WhenReady: a call shades with the generic kernel until the scene's specialised
// program has been built in the background (host/lib/background.hpp), then with it, and the
// two give the same bits, so that a sequence of frames does not change when the kernel does.
// The suite runs with CLSHADE_BUILDER=wait (every call's kernel fixed); these tests choose the
// background builder themselves, with a program cache of their own so that the scene's
// program is new to it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "background.hpp"
#include "clshade/clshade.hpp"
#include "clshade/program_cache.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

using test::ScopedEnv;

// A cold build here takes seconds; on a loaded two-core machine, tens of them.
constexpr double kPatienceSeconds = 300.0;

struct Frames {
  std::vector<float> generic, specialised;
  std::size_t generic_frames = 0;
};

// Shades `samples` every 20 ms until the specialised kernel is in use; the first (generic) and
// the first specialised frame's outputs.
Frames shade_until_specialised(const Shader& shader, const Scene& scene, const SampleBuffer& s,
                               ShadeOptions o) {
  o.specialise = Specialise::WhenReady;
  Frames f;
  OutputBuffer out;
  out.resize(s.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    const ShadeStats stats = shader.shade(scene, s.view(), out.view(), o);
    if (stats.specialised) {
      f.specialised = out.rgb;
      return f;
    }
    if (f.generic_frames++ == 0) f.generic = out.rgb;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
        kPatienceSeconds) {
      ADD_FAILURE() << "the specialised kernel was not in use after " << kPatienceSeconds << " s";
      return f;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void expect_same_bits(const std::vector<float>& a, const std::vector<float>& b,
                      const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t differ = 0, first = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::memcmp(&a[k], &b[k], sizeof(float)) != 0 && differ++ == 0) first = k;
  EXPECT_EQ(differ, 0u) << what << ": " << differ << " values differ, first at " << first << ": "
                        << a[first] << " vs " << b[first];
}

// One material per sample run and a table of four, so that both the plain and the general
// kernel have work.
struct Workload {
  Scene scene;
  SampleBuffer samples;
};
Workload workload(unsigned seed, int materials) {
  std::mt19937 rng(seed);
  test::SceneRecipe r;
  r.materials = materials;
  Workload w{test::random_scene(rng, r), test::random_samples(rng, 3000, materials)};
  return w;
}

void expect_swap_gives_the_same_bits(const char* builder) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", builder);
  Context ctx;  // a Context of its own: nothing of the scene's is in its memory
  Shader shader(ctx);
  for (Precision p : {Precision::Precise, Precision::Fast}) {
    const Workload w = workload(91 + static_cast<unsigned>(p), 4);
    ShadeOptions o;
    o.precision = p;
    const Frames f = shade_until_specialised(shader, w.scene, w.samples, o);
    EXPECT_GE(f.generic_frames, 1u) << "the first call waited for the specialised build";
    expect_same_bits(f.generic, f.specialised,
                     std::string(to_string(p)) + ", generic then specialised frame");
  }
}

TEST(Tiering, WhenReadyShadesGenericThenSpecialisedWithTheSameBitsViaTheHelperProcess) {
  expect_swap_gives_the_same_bits(nullptr);  // the helper built with the library
}

TEST(Tiering, WhenReadyWorksWithABuildThreadInsteadOfTheHelper) {
  expect_swap_gives_the_same_bits("thread");
}

TEST(Tiering, AHelperThatCannotRunFallsBackToABuildThread) {
  expect_swap_gives_the_same_bits("/nonexistent/clshade-builder");
}

TEST(Tiering, TheHelperStoresTheProgramForTheNextProcess) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const Workload w = workload(17, 0);
  {
    Context ctx;
    shade_until_specialised(Shader(ctx), w.scene, w.samples, {});
  }
  // The helper writes clshade's entry after the kernel is launched; give it the time to.
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    Context fresh;
    OutputBuffer out;
    out.resize(w.samples.size());
    const ProgramCacheCounters before = program_cache_counters();
    const ShadeStats stats = Shader(fresh).shade(w.scene, w.samples.view(), out.view());
    if (stats.specialised) {
      EXPECT_GT(program_cache_counters().disk_loads, before.disk_loads);
      EXPECT_EQ(program_cache_counters().builds, before.builds)
          << "the first call of a new process built a program";
      return;
    }
    ASSERT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              kPatienceSeconds)
        << "no process found the helper's program in the cache";
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// A one-shot caller (`clshade render`) goes within milliseconds of its first call, while the
// helper still builds the specialised program and the programs the call built itself wait in
// the queue to be stored. They must still reach the disk cache, so that the next process loads
// every program and builds none.
TEST(Tiering, JobsStillQueuedWhenTheContextGoesReachTheDiskCache) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const Workload w = workload(67, 4);  // four materials: the general kernel has work too
  OutputBuffer out;
  out.resize(w.samples.size());
  const ProgramCacheCounters before = program_cache_counters();
  {
    Context ctx;
    EXPECT_FALSE(Shader(ctx).shade(w.scene, w.samples.view(), out.view()).specialised);
  }
  // The generic programs the call compiled here, and the specialised one the helper builds.
  const std::uint64_t built_here = program_cache_counters().builds - before.builds;
  ASSERT_GE(built_here, 2u) << "the call was to build its generic programs from source";
  auto entries = [&] {
    std::size_t n = 0;
    for (const auto& e : std::filesystem::directory_iterator(cache.path()))
      n += e.path().extension() == ".clprog";
    return n;
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (entries() < built_here + 1) {
    ASSERT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              kPatienceSeconds)
        << entries() << " programs in the cache, " << built_here + 1 << " expected";
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  Context next;
  const ProgramCacheCounters loaded = program_cache_counters();
  EXPECT_TRUE(Shader(next).shade(w.scene, w.samples.view(), out.view()).specialised);
  EXPECT_EQ(program_cache_counters().builds, loaded.builds) << "the next Context built a program";
}

// The processes whose command line holds every one of `parts`, from /proc. (The helper detaches
// from its caller, so it is not found among the caller's children.)
std::vector<int> processes_with(const std::vector<std::string>& parts) {
  std::vector<int> found;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    const std::string cmdline((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
    bool all = !cmdline.empty();
    for (const std::string& p : parts) all = all && cmdline.find(p) != std::string::npos;
    if (all) found.push_back(std::stoi(pid));
  }
  return found;
}

// The helper's command line names the process it serves (--for-pid), NUL-separated in /proc.
std::string this_process_tag() {
  return std::string("--for-pid") + '\0' + std::to_string(::getpid()) + '\0';
}

// Starts a cold compile of a new feature set on `ctx` in the background (so that its helper runs
// a while) and returns this process's helpers whose command line also holds `also`, waiting up
// to 10 s for one to show up.
std::vector<int> helpers_of_a_cold_build(Context& ctx, unsigned seed, const std::string& also) {
  const Workload w = workload(seed, 0);
  ShadeOptions o;
  o.build_nonce = std::random_device{}() | 1u;
  OutputBuffer out;
  out.resize(w.samples.size());
  EXPECT_FALSE(Shader(ctx).shade(w.scene, w.samples.view(), out.view(), o).specialised);
  std::vector<std::string> parts = {"clshade-builder", this_process_tag()};
  if (!also.empty()) parts.push_back(also);
  std::vector<int> helpers;
  const auto t0 = std::chrono::steady_clock::now();
  while ((helpers = processes_with(parts)).empty() &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 10.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return helpers;
}

// The helper outlives a one-shot caller such as `clshade render ... | cat`: holding the caller's
// standard streams, it kept such a pipe open until its compile ended, and the pipe's reader
// waited seconds for a result that was long written. Its streams must be /dev/null.
TEST(Tiering, TheHelperHoldsNoneOfTheCallersStandardStreams) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  Context ctx;
  const std::vector<int> helpers = helpers_of_a_cold_build(ctx, 53, "");
  ASSERT_FALSE(helpers.empty()) << "no clshade-builder process was seen during the build";
  for (int fd = 0; fd < 3; ++fd) {
    std::error_code ec;
    const std::string link = "/proc/" + std::to_string(helpers[0]) + "/fd/" + std::to_string(fd);
    const std::filesystem::path target = std::filesystem::read_symlink(link, ec);
    if (ec && !std::filesystem::exists("/proc/" + std::to_string(helpers[0]))) {
      GTEST_FAIL() << "the helper ended before its streams could be read";
    }
    EXPECT_EQ(target.string(), "/dev/null") << "descriptor " << fd << " of the helper";
  }
}

// CLSHADE_BUILDER_NICE lowers the helper's session below the caller's frames: the library
// passes it on, and where the kernel groups processes by session (Linux autogroup, whose
// /proc/<pid>/autogroup the helper writes), the helper's session carries it.
TEST(Tiering, TheHelpersSessionTakesClshadeBuilderNice) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  ScopedEnv nice("CLSHADE_BUILDER_NICE", "19");
  Context ctx;
  const std::vector<int> helpers =
      helpers_of_a_cold_build(ctx, 61, std::string("--session-nice") + '\0' + "19" + '\0');
  ASSERT_FALSE(helpers.empty()) << "no clshade-builder process with --session-nice 19 was seen";
  const auto t0 = std::chrono::steady_clock::now();
  auto waited = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const std::string path = "/proc/" + std::to_string(helpers[0]) + "/autogroup";
  if (!std::filesystem::exists("/proc/self/autogroup")) return;  // no autogroups to carry it
  // The helper sets it just after it starts its session: read until it has.
  std::string line;
  while (waited() < 10.0) {
    std::ifstream in(path);
    if (!std::getline(in, line)) break;  // the helper has ended
    if (line.find(" nice 19") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_NE(line.find(" nice 19"), std::string::npos) << path << ": '" << line << "'";
}

// `clshade render` and `clshade shade` exit before a background build could serve them: the
// helper they start builds for later runs, so they ask for its lowest priority, unless the user
// set CLSHADE_BUILDER_NICE. A stand-in helper records the arguments the library gives it.
TEST(Tiering, OneShotCommandsAskForTheLowestHelperPriority) {
  test::TempDir dir;
  const std::string log = dir.file("helper-arguments.txt");
  const std::string helper = dir.file("fake-helper.sh");
  {
    std::ofstream script(helper);
    script << "#!/bin/sh\nprintf '%s\\n' \"$@\" >> \"$FAKE_HELPER_ARGUMENTS\"\n";
  }
  std::filesystem::permissions(helper, std::filesystem::perms::owner_all);
  // The session nice each run's helper was given: the argument after --session-nice.
  auto session_nice = [&](const std::string& user_setting) {
    std::filesystem::remove(log);
    test::TempDir cache;  // the scene's specialised program is new to it
    const std::string env = "env -u CLSHADE_BUILDER_NICE " + user_setting +
                            " CLSHADE_BUILDER=" + helper + " FAKE_HELPER_ARGUMENTS=" + log +
                            " CLSHADE_CACHE_DIR=" + cache.path();
    const test::CliRun r =
        test::run_cli("render --width 16 --height 16 --out " + dir.file("r.png"), env);
    EXPECT_EQ(r.code, 0) << r.output;
    std::ifstream in(log);
    std::string line, value;
    bool next = false;
    while (std::getline(in, line)) {
      if (next) value = line;
      next = line == "--session-nice";
    }
    return value;
  };
  EXPECT_EQ(session_nice(""), "19") << "clshade render's helper, CLSHADE_BUILDER_NICE unset";
  EXPECT_EQ(session_nice("CLSHADE_BUILDER_NICE=4"), "4") << "the user's setting";
}

// What the library reads from CLSHADE_BUILDER_NICE: a whole number from 0 to 19; anything else
// is reported on stderr (once a process) and read as 0, the default.
TEST(Tiering, ClshadeBuilderNiceTakesWholeNumbersFrom0To19) {
  {
    ScopedEnv v("CLSHADE_BUILDER_NICE", "not a number");
    testing::internal::CaptureStderr();
    EXPECT_EQ(builder_setting().session_nice, 0);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("CLSHADE_BUILDER_NICE"), std::string::npos) << err;
  }
  const std::pair<const char*, int> cases[] = {{nullptr, 0},
                                               {"", 0},
                                               {"0", 0},
                                               {"7", 7},
                                               {"19", 19},
                                               {"20", 0},
                                               {"-1", 0},
                                               {"7x", 0},
                                               {" 7", 0},
                                               {"1e1", 0},
                                               {"99999999999999999999", 0}};
  for (const auto& [value, expected] : cases) {
    ScopedEnv v("CLSHADE_BUILDER_NICE", value);
    const BuilderSetting setting = builder_setting();
    EXPECT_EQ(setting.session_nice, expected) << (value ? value : "(unset)");
    // Only a valid value overrides a default of the library's (kStartedAheadSessionNice).
    const bool valid = value && (std::strcmp(value, "0") == 0 || expected != 0);
    EXPECT_EQ(setting.session_nice_given, valid) << (value ? value : "(unset)");
  }
}

// A helper started ahead (Context::start_background_builder) has paid the driver's start-up
// before its first job, and its caller shades frames meanwhile: its session gets
// kStartedAheadSessionNice unless the user set CLSHADE_BUILDER_NICE. A stand-in helper records
// the arguments the library gives it.
TEST(Tiering, AHelperStartedAheadTakesItsOwnDefaultPriorityOrTheUsers) {
  test::TempDir dir, cache;
  ScopedEnv cache_dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  const std::string helper = dir.file("fake-helper.sh");
  {
    std::ofstream script(helper);
    script << "#!/bin/sh\nprintf '%s\\n' \"$@\" > \"$FAKE_HELPER_ARGUMENTS\"\n";
  }
  std::filesystem::permissions(helper, std::filesystem::perms::owner_all);
  ScopedEnv mode("CLSHADE_BUILDER", helper.c_str());
  Context ctx;
  auto session_nice = [&](const char* user_setting, const std::string& log) {
    ScopedEnv nice("CLSHADE_BUILDER_NICE", user_setting);
    // A helper of its own for each setting: the environment is part of a helper's identity.
    ScopedEnv where("FAKE_HELPER_ARGUMENTS", log.c_str());
    EXPECT_FALSE(ctx.start_background_builder(0.0)) << "the stand-in never reports its start-up";
    const auto t0 = std::chrono::steady_clock::now();
    std::string line, value;
    while (value.empty() &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 30.0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::ifstream in(log);
      bool next = false;
      while (std::getline(in, line)) {
        if (next) value = line;
        next = line == "--session-nice";
      }
    }
    return value;
  };
  EXPECT_EQ(session_nice(nullptr, dir.file("unset.txt")), std::to_string(kStartedAheadSessionNice))
      << "CLSHADE_BUILDER_NICE unset";
  EXPECT_EQ(session_nice("0", dir.file("zero.txt")), "0") << "the user's setting";
  EXPECT_EQ(session_nice("12", dir.file("twelve.txt")), "12") << "the user's setting";
}

// Processes that meet a new feature set at the same moment (a render farm's frames, a test
// suite) each start a helper for it. The helpers take turns on a lock by the cache entry: one
// compiles, the others wait and then load its program, instead of compiling it once each on
// the cores the frames need. Three Contexts stand for three processes here: the Contexts of one
// process share a helper, unless the environment a helper would inherit differs, so each
// Context starts its background build under a CLSHADE_ variable of its own, and gets a helper
// of its own, as three processes would.
TEST(Tiering, HelpersForTheSameProgramCompileItOnce) {
  test::TempDir cache, driver_cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  // The helpers' driver cache is empty too, so that the first compile takes seconds. (A build
  // nonce would do that as well, but its programs are never stored, by design.)
  ScopedEnv pocl_dir("POCL_CACHE_DIR", driver_cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const Workload w = workload(59, 0);
  const ShadeOptions o;
  std::vector<Context> contexts(3);
  std::vector<Shader> shaders;
  for (const Context& c : contexts) shaders.emplace_back(c);
  // The generic kernels in the cache first (built and stored by this process), so that the only
  // helpers started below are those for the specialised program.
  ShadeOptions generic = o;
  generic.specialise = Specialise::Never;
  shaders[0].prepare(w.scene, generic);
  const ProgramCacheCounters before = program_cache_counters();
  OutputBuffer out;
  out.resize(w.samples.size());
  // Every helper starts before the first can have finished a cold compile (seconds).
  for (std::size_t k = 0; k < shaders.size(); ++k) {
    ScopedEnv tag("CLSHADE_TEST_HELPER_TAG", std::to_string(k).c_str());
    EXPECT_FALSE(shaders[k].shade(w.scene, w.samples.view(), out.view(), o).specialised);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (const Shader& s : shaders) {
    while (!s.shade(w.scene, w.samples.view(), out.view(), o).specialised) {
      ASSERT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                kPatienceSeconds)
          << "a Context never swapped to the specialised kernel";
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  const ProgramCacheCounters after = program_cache_counters();
  EXPECT_EQ(after.helper_builds - before.helper_builds, 1u)
      << "helpers compiled the same program more than once";
  EXPECT_EQ(after.helper_loads - before.helper_loads, 2u);
  EXPECT_EQ(after.helper_starts - before.helper_starts, 3u);
}

// A scene of `seed` new to every cache (its own build nonce), shaded until it is specialised.
void shade_a_new_feature_set_until_specialised(const Shader& shader, unsigned seed) {
  const Workload w = workload(seed, 0);
  ShadeOptions o;
  o.build_nonce = std::random_device{}() | 1u;
  const Frames f = shade_until_specialised(shader, w.scene, w.samples, o);
  EXPECT_FALSE(f.specialised.empty()) << "seed " << seed;
}

// A process that meets one new feature set after another (a user toggling light types) sends
// them all to the helper it started for the first: the driver's start-up, about half a second
// of every first compile in a process on PoCL, is paid once. Two Contexts, as two parts of an
// application would have, share it too.
TEST(Tiering, OneHelperServesEveryNewFeatureSetOfTheProcess) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const ProgramCacheCounters before = program_cache_counters();
  Context first, second;
  const Shader a(first), b(second);
  // Two scenes with different feature sets, each new to the cache (its own build nonce too).
  for (const auto& [shader, seed] : {std::pair<const Shader*, unsigned>{&a, 61u}, {&b, 67u}})
    shade_a_new_feature_set_until_specialised(*shader, seed);
  const ProgramCacheCounters after = program_cache_counters();
  EXPECT_EQ(after.helper_builds - before.helper_builds, 2u);
  EXPECT_EQ(after.helper_starts - before.helper_starts, 1u)
      << "each new feature set started a helper of its own";
}

// Context::start_background_builder: an interactive application starts the helper at
// start-up, and the helper makes the driver's first compile of a process then (about 1 s more
// than a later compile on PoCL 3.1), not in the first new feature set's build. The helper it
// started is the one that builds that feature set, and its warm-up program, which had to miss
// PoCL's cache to warm anything, leaves nothing in that cache.
TEST(Tiering, AHelperStartedAheadServesTheFirstNewFeatureSetAndLeavesNoWarmUpProgram) {
  test::TempDir cache, driver_cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv pocl_dir("POCL_CACHE_DIR", driver_cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  // What other helpers left in PoCL's cache: one killed an hour ago, whose warm-up program goes,
  // and one building its warm-up now, whose program stays (process ids no helper here has).
  namespace fs = std::filesystem;
  const fs::path stale = fs::path(driver_cache.path()) / ("AB/STALE/clshade_builder_warm_up_1");
  const fs::path building = fs::path(driver_cache.path()) / ("CD/NOW/clshade_builder_warm_up_2");
  fs::create_directories(stale);
  fs::create_directories(building);
  fs::last_write_time(stale, fs::file_time_type::clock::now() - std::chrono::hours(1));
  const ProgramCacheCounters before = program_cache_counters();
  Context ctx;
  ASSERT_TRUE(ctx.start_background_builder(kPatienceSeconds))
      << "the helper did not report its start-up done";
  EXPECT_FALSE(fs::exists(stale.parent_path())) << "a warm-up left an hour ago stayed";
  EXPECT_TRUE(fs::exists(building)) << "the warm-up another helper is building was removed";
  fs::remove_all(building.parent_path());
  EXPECT_EQ(program_cache_counters().helper_starts - before.helper_starts, 1u);
  // Once started, again: at once, and no second helper.
  EXPECT_TRUE(ctx.start_background_builder());
  EXPECT_TRUE(Context().start_background_builder()) << "another Context of the process";
  EXPECT_EQ(program_cache_counters().helper_starts - before.helper_starts, 1u);
  std::size_t warm_programs = 0, programs = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(driver_cache.path())) {
    if (e.path().filename() == "program.bc") ++programs;
    if (e.path().filename().string().rfind("clshade_builder_warm_up", 0) == 0) ++warm_programs;
  }
  EXPECT_EQ(warm_programs, 0u) << "the warm-up program stayed in PoCL's cache";
  EXPECT_EQ(programs, 0u) << "the start-up left programs in PoCL's cache";

  shade_a_new_feature_set_until_specialised(Shader(ctx), 71);
  const ProgramCacheCounters after = program_cache_counters();
  EXPECT_EQ(after.helper_builds - before.helper_builds, 1u);
  EXPECT_EQ(after.helper_starts - before.helper_starts, 1u)
      << "the build went to a helper other than the one started ahead";
}

// Where no helper takes the builds, there is nothing to start: false at once, no helper
// process, and the calls shade as before.
TEST(Tiering, StartingTheBuilderAheadSaysFalseWhereNoHelperBuilds) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  const ProgramCacheCounters before = program_cache_counters();
  Context ctx;
  for (const char* builder : {"wait", "thread", "/nonexistent/clshade-builder"}) {
    ScopedEnv mode("CLSHADE_BUILDER", builder);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(ctx.start_background_builder(60.0)) << builder;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0)
        << builder << ": it waited for a helper that cannot come";
  }
  {
    ScopedEnv no_disk_cache("CLSHADE_CACHE_DIR", "off");
    ScopedEnv mode("CLSHADE_BUILDER", nullptr);
    EXPECT_FALSE(ctx.start_background_builder(60.0))
        << "the helper hands its programs over through the disk cache, which is off";
  }
  EXPECT_EQ(program_cache_counters().helper_starts - before.helper_starts, 0u);
}

TEST(Tiering, StartingTheBuilderAheadRejectsANegativeOrNonFiniteWaitAndAnEmptyContext) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const ProgramCacheCounters before = program_cache_counters();
  Context ctx;
  for (double wait : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(ctx.start_background_builder(wait), InputError) << wait;
  Context moved = std::move(ctx);
  EXPECT_THROW(ctx.start_background_builder(), Error);  // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(program_cache_counters().helper_starts - before.helper_starts, 0u)
      << "a rejected call started a helper";
}

// A package that carries the helper where neither the install prefix nor the build tree is
// (the Python wheel) names it: the library then runs that one unless CLSHADE_BUILDER says
// otherwise, and a path that cannot be run is refused at once, not at the first build.
TEST(Tiering, ABackgroundBuilderPathNamedAtStartUpIsTheOneTheLibraryRuns) {
  test::TempDir dir;
  const std::string copy = dir.file("clshade-builder");
  std::filesystem::copy_file(CLSHADE_BINARY_DIR "/clshade-builder", copy);
  const std::string not_executable = dir.file("plain-file");
  std::ofstream(not_executable) << "not a program\n";
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const std::string before = background_builder_path();
  EXPECT_EQ(before, CLSHADE_BINARY_DIR "/clshade-builder") << "the build tree's helper";
  for (const std::string& bad : {not_executable, dir.path(), dir.file("missing")}) {
    EXPECT_THROW(set_background_builder_path(bad), InputError) << bad;
    EXPECT_EQ(background_builder_path(), before) << "a refused path was kept: " << bad;
  }
  set_background_builder_path(copy);
  EXPECT_EQ(background_builder_path(), copy);
  EXPECT_EQ(builder_setting().helper, copy);
  {
    ScopedEnv named("CLSHADE_BUILDER", "/opt/elsewhere/clshade-builder");
    EXPECT_EQ(background_builder_path(), "/opt/elsewhere/clshade-builder");
  }
  for (const char* in_process : {"thread", "wait"}) {
    ScopedEnv named("CLSHADE_BUILDER", in_process);
    EXPECT_EQ(background_builder_path(), "") << in_process;
  }
  {
    // The helper named is the one started: its start-up report comes back.
    test::TempDir cache;
    ScopedEnv cache_dir("CLSHADE_CACHE_DIR", cache.path().c_str());
    Context ctx;
    EXPECT_TRUE(ctx.start_background_builder(kPatienceSeconds));
  }
  set_background_builder_path("");
  EXPECT_EQ(background_builder_path(), before) << "an empty path goes back to the defaults";
}

TEST(Tiering, NeverAndAlwaysDoNotDependOnTheBackground) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const Workload w = workload(23, 2);
  Context ctx;
  Shader shader(ctx);
  OutputBuffer never, always;
  never.resize(w.samples.size());
  always.resize(w.samples.size());
  ShadeOptions o;
  o.specialise = Specialise::Never;
  for (int i = 0; i < 3; ++i)
    EXPECT_FALSE(shader.shade(w.scene, w.samples.view(), never.view(), o).specialised);
  o.specialise = Specialise::Always;
  EXPECT_TRUE(shader.shade(w.scene, w.samples.view(), always.view(), o).specialised);
  expect_same_bits(never.rgb, always.rgb, "never against always");
}

TEST(Tiering, WaitModeMakesWhenReadyBuildInTheCall) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", "wait");
  const Workload w = workload(29, 0);
  Context ctx;
  OutputBuffer out;
  out.resize(w.samples.size());
  const ShadeStats stats = Shader(ctx).shade(w.scene, w.samples.view(), out.view());
  EXPECT_TRUE(stats.specialised);
  EXPECT_GT(stats.build_seconds, 0.0);
}

// Several threads shade with one Shader while the specialised program builds and swaps in:
// every frame of every thread equals the single-threaded result, bit for bit.
TEST(Tiering, ThreadsSharingAShaderStayCorrectWhileABackgroundBuildFinishes) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  ScopedEnv mode("CLSHADE_BUILDER", nullptr);
  const Workload w = workload(37, 3);
  Context ctx;
  const Shader shader(ctx);
  OutputBuffer expected;
  expected.resize(w.samples.size());
  ShadeOptions never;
  never.specialise = Specialise::Never;
  shader.shade(w.scene, w.samples.view(), expected.view(), never);

  std::atomic<bool> swapped{false};
  std::atomic<int> wrong{0}, frames{0}, specialised_frames{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    OutputBuffer out;
    out.resize(w.samples.size());
    // Until some frame has used the specialised kernel, and a few frames beyond.
    int after = 0;
    while (after < 5) {
      const ShadeStats stats = shader.shade(w.scene, w.samples.view(), out.view());
      frames++;
      if (stats.specialised) {
        swapped = true;
        specialised_frames++;
      }
      if (swapped) ++after;
      if (std::memcmp(out.rgb.data(), expected.rgb.data(), out.rgb.size() * sizeof(float)) != 0)
        wrong++;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
          kPatienceSeconds)
        break;
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  EXPECT_TRUE(swapped) << "the specialised kernel was never used";
  EXPECT_GT(specialised_frames.load(), 0);
  EXPECT_EQ(wrong.load(), 0) << "of " << frames.load() << " frames";
}

// A Context destroyed while its background build runs: nothing dangles (the thread is joined,
// a helper process finishes on its own).
TEST(Tiering, DestroyingTheContextDuringABackgroundBuildIsSafe) {
  test::TempDir cache;
  ScopedEnv dir("CLSHADE_CACHE_DIR", cache.path().c_str());
  for (const char* builder : {"thread", static_cast<const char*>(nullptr)}) {
    ScopedEnv mode("CLSHADE_BUILDER", builder);
    const Workload w = workload(builder ? 41 : 43, 0);
    OutputBuffer out;
    out.resize(w.samples.size());
    {
      Context ctx;
      EXPECT_FALSE(Shader(ctx).shade(w.scene, w.samples.view(), out.view()).specialised);
    }
    EXPECT_TRUE(std::isfinite(out.rgb[0]));
  }
}

}  // namespace
}  // namespace clshade
