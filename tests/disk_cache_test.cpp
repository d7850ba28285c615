// The on-disk program cache: entries written after a build load bit-identical programs in a
// fresh context, and anything wrong with an entry (corruption, truncation, a foreign key, a
// binary the driver refuses) is detected, rebuilt from source and rewritten, never trusted.
#include "disk_cache.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <random>
#include <thread>

#include "clshade/clshade.hpp"
#include "pocl_bundle.hpp"
#include "program_cache.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<unsigned char>;

using test::ScopedEnv;

// A cache directory of the test's own.
struct CacheDir {
  test::TempDir tmp;
  std::string path = tmp.file("cache");
  ScopedEnv env{"CLSHADE_CACHE_DIR", path.c_str()};
};

std::vector<fs::path> entries(const std::string& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".clprog") out.push_back(e.path());
  return out;
}

std::vector<fs::path> all_files(const std::string& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

Bytes read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const Bytes& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// The header's layout is the file format's contract: key length at byte 12, key at byte 32.
std::string key_of(const Bytes& file) {
  if (file.size() < 32) return "";
  std::uint32_t n = 0;
  for (int i = 0; i < 4; ++i) n |= static_cast<std::uint32_t>(file[12 + i]) << (8 * i);
  if (file.size() < 32 + n) return "";
  return std::string(reinterpret_cast<const char*>(file.data() + 32), n);
}

std::string replace_line(std::string key, const std::string& field, const std::string& value) {
  const std::size_t at = key.find("\n" + field + ": ");
  EXPECT_NE(at, std::string::npos) << field << " missing from the key:\n" << key;
  if (at == std::string::npos) return key;
  const std::size_t begin = at + field.size() + 3, end = key.find('\n', begin);
  return key.replace(begin, end - begin, value);
}

// The cache entry of the scene's own program (kernels/shade.cl), among `files`.
fs::path scene_entry(const std::vector<fs::path>& files) {
  for (const fs::path& f : files)
    if (key_of(read_bytes(f)).find("\nentry: shade.cl\n") != std::string::npos) return f;
  ADD_FAILURE() << "no entry for shade.cl among " << files.size() << " files";
  return files.empty() ? fs::path() : files[0];
}

// What get_program did during one step.
struct Delta {
  disk_cache::Counters before = disk_cache::counters();
  disk_cache::Counters after() const { return disk_cache::counters(); }
  std::uint64_t builds() const { return after().builds - before.builds; }
  std::uint64_t loads() const { return after().disk_loads - before.disk_loads; }
  std::uint64_t stores() const { return after().stores - before.stores; }
  std::uint64_t store_failures() const { return after().store_failures - before.store_failures; }
  std::uint64_t rejected() const { return after().rejected - before.rejected; }
  std::uint64_t memory_hits() const { return after().memory_hits - before.memory_hits; }
};

struct Shaded {
  std::vector<float> rgb, ambient, diffuse, specular;
};

// A fixed scene and samples: the same program every run, so PoCL's own cache keeps rebuilds
// short. 301 samples run both the vector kernel and the scalar remainder.
struct Workload {
  Scene scene;
  SampleBuffer samples;
};

Workload make_workload() {
  std::mt19937 rng(20240611);
  test::SceneRecipe recipe;
  recipe.materials = 3;
  Scene scene = test::random_scene(rng, recipe);
  return Workload{std::move(scene), test::random_samples(rng, 301, 3)};
}

const Workload& workload() {
  static const Workload w = make_workload();
  return w;
}

// The programs a call needs, each an entry of the cache: the scene's kernel, and the general and
// validation kernels (Shader::prepare builds, launches and stores the three).
constexpr std::size_t kPrograms = 3;

// Shading in a context of its own, as a new process would: prepared first, which is what
// stores the programs (a call alone leaves the store to a background helper, and the tests run
// without one).
Shaded shade_fresh(const ShadeOptions& options = {}) {
  const Workload& w = workload();
  Context ctx;
  Shader shader(ctx);
  shader.prepare(w.scene, options);
  const std::size_t n = w.samples.size();
  Shaded s;
  for (auto* v : {&s.rgb, &s.ambient, &s.diffuse, &s.specular}) v->assign(3 * n, -1.0f);
  Outputs out;
  out.rgb = s.rgb;
  out.ambient = s.ambient;
  out.diffuse = s.diffuse;
  out.specular = s.specular;
  shader.shade(w.scene, w.samples.view(), out, options);
  return s;
}

void expect_same_bits(const Shaded& a, const Shaded& b) {
  const std::vector<float> Shaded::*fields[] = {&Shaded::rgb, &Shaded::ambient, &Shaded::diffuse,
                                                &Shaded::specular};
  for (auto f : fields) {
    const auto &x = a.*f, &y = b.*f;
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      std::uint32_t bx, by;
      std::memcpy(&bx, &x[i], 4);
      std::memcpy(&by, &y[i], 4);
      ASSERT_EQ(bx, by) << "float " << i << ": " << x[i] << " vs " << y[i];
    }
  }
}

// The output of a build from source with no disk cache, to compare the cached ones against.
const Shaded& reference_output() {
  static const Shaded s = [] {
    ScopedEnv off("CLSHADE_CACHE_DIR", "off");
    return shade_fresh();
  }();
  return s;
}

TEST(DiskCache, Fnv1aMatchesThePublishedTestVectors) {
  // File names and checksums must mean the same in every build and on every machine.
  EXPECT_EQ(disk_cache::fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(disk_cache::fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(disk_cache::fnv1a64("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(disk_cache::hex64(0xaf63dc4c8601ec8cull), "af63dc4c8601ec8c");
  EXPECT_EQ(disk_cache::hex64(1), "0000000000000001");
}

TEST(DiskCache, DecodeAcceptsOnlyAWholeEntryForExactlyItsKey) {
  const std::string key = "clshade program cache 1\ndevice: d\noptions: -DX\n";
  Bytes binary(1000);
  for (std::size_t i = 0; i < binary.size(); ++i) binary[i] = static_cast<unsigned char>(i * 7);
  const Bytes file = disk_cache::encode(key, binary);
  std::string why;
  auto ok = disk_cache::decode(file, key, &why);
  ASSERT_TRUE(ok) << why;
  EXPECT_EQ(*ok, binary);

  auto rejects = [&](Bytes f, const std::string& k, const std::string& reason) {
    std::string w;
    EXPECT_FALSE(disk_cache::decode(f, k, &w)) << reason;
    EXPECT_FALSE(w.empty()) << reason;
  };
  for (std::size_t at : {std::size_t{0}, std::size_t{9}, std::size_t{13}, std::size_t{20},
                         std::size_t{27}, std::size_t{32}, 32 + key.size(), file.size() - 1}) {
    Bytes f = file;
    f[at] ^= 0x01;
    rejects(f, key, "one bit flipped at byte " + std::to_string(at));
  }
  for (std::size_t size : {std::size_t{0}, std::size_t{10}, std::size_t{31}, file.size() - 1}) {
    rejects(Bytes(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(size)), key,
            "truncated to " + std::to_string(size));
  }
  Bytes longer = file;
  longer.push_back(0);
  rejects(longer, key, "one byte appended");
  rejects(file, key + " ", "a longer key");
  rejects(file, "clshade program cache 1\ndevice: e\noptions: -DX\n", "another key, same length");
  Bytes v2 = file;
  v2[8] = 2;
  rejects(v2, key, "format version 2");
  rejects(disk_cache::encode(key, {}), key, "an empty binary");
}

TEST(DiskCache, DirectoryFollowsTheEnvironment) {
  ScopedEnv home("HOME", "/home/someone");
  ScopedEnv xdg("XDG_CACHE_HOME", nullptr);
  {
    ScopedEnv dir("CLSHADE_CACHE_DIR", nullptr);
    EXPECT_EQ(disk_cache::directory(), "/home/someone/.cache/clshade");
    ScopedEnv x("XDG_CACHE_HOME", "/var/cache/me");
    EXPECT_EQ(disk_cache::directory(), "/var/cache/me/clshade");
    // The XDG spec says relative paths are invalid and must be ignored.
    ScopedEnv rel("XDG_CACHE_HOME", "relative/cache");
    EXPECT_EQ(disk_cache::directory(), "/home/someone/.cache/clshade");
  }
  {
    ScopedEnv dir("CLSHADE_CACHE_DIR", "/tmp/mine");
    EXPECT_EQ(disk_cache::directory(), "/tmp/mine");
  }
  {
    ScopedEnv dir("CLSHADE_CACHE_DIR", "");
    EXPECT_EQ(disk_cache::directory(), "/home/someone/.cache/clshade");
  }
  {
    ScopedEnv dir("CLSHADE_CACHE_DIR", "off");
    std::string origin;
    EXPECT_EQ(disk_cache::directory(&origin), "");
    EXPECT_EQ(origin, "CLSHADE_CACHE_DIR=off");
  }
}

TEST(DiskCache, StoredProgramLoadsInAFreshContextAndShadesBitForBit) {
  const Shaded& reference = reference_output();
  CacheDir cache;
  Delta first;
  Shaded built = shade_fresh();
  EXPECT_EQ(first.builds(), kPrograms);
  EXPECT_EQ(first.loads(), 0u);
  EXPECT_EQ(first.stores(), kPrograms);
  expect_same_bits(built, reference);

  const auto files = entries(cache.path);
  ASSERT_EQ(files.size(), kPrograms);
  EXPECT_EQ(all_files(cache.path).size(), kPrograms) << "temporary files left behind";
  const fs::path scene_file = scene_entry(files);
  const Bytes file = read_bytes(scene_file);
  const std::string key = key_of(file);
  // Named by the key's stable hash; the key holds everything the binary depends on: the
  // device's version string carries PoCL's device build hash ("HSTR: ...") and the driver's
  // the PoCL version.
  EXPECT_EQ(scene_file.filename().string(),
            disk_cache::hex64(disk_cache::fnv1a64(key)) + ".clprog");
  const DeviceInfo device = Context().device();
  EXPECT_NE(key.find("\ndevice: " + device.device_name + "\n"), std::string::npos) << key;
  EXPECT_NE(key.find("\ndevice version: " + device.device_version + "\n"), std::string::npos)
      << key;
  EXPECT_NE(key.find("\ndriver: " + device.driver_version + "\n"), std::string::npos) << key;
  EXPECT_NE(key.find("\nsource fnv1a64: " +
                     disk_cache::hex64(disk_cache::fnv1a64(kernel_source("shade.cl"))) + "\n"),
            std::string::npos)
      << key;
  EXPECT_NE(key.find("\noptions: -cl-std=CL1.2 "), std::string::npos) << key;
  std::string why;
  ASSERT_TRUE(disk_cache::decode(file, key, &why)) << why;

  Delta second;
  Shaded loaded = shade_fresh();
  EXPECT_EQ(second.builds(), 0u);
  EXPECT_EQ(second.loads(), kPrograms);
  EXPECT_EQ(second.stores(), 0u);
  expect_same_bits(loaded, reference);
  EXPECT_EQ(read_bytes(scene_file), file) << "a load must not rewrite the entry";
}

TEST(DiskCache, CacheDirectoryIsReadAtEachLookup) {
  CacheDir a;
  shade_fresh();
  EXPECT_EQ(entries(a.path).size(), kPrograms);
  test::TempDir other;
  ScopedEnv b("CLSHADE_CACHE_DIR", other.path().c_str());
  Delta d;
  shade_fresh();
  EXPECT_EQ(d.builds(), kPrograms);
  EXPECT_EQ(entries(other.path()).size(), kPrograms);
}

TEST(DiskCache, MemoryHitsNeedTheSameDriverVersion) {
  ScopedEnv off("CLSHADE_CACHE_DIR", "off");
  Context ctx;
  Shader shader(ctx);
  shader.prepare(workload().scene);
  Delta same;
  EXPECT_EQ(shader.prepare(workload().scene).source, PrepareStats::Source::Memory);
  EXPECT_EQ(same.memory_hits(), kPrograms);
  // A driver upgrade inside one context cannot happen, but the key must still tell them apart.
  context_impl(ctx).info.driver_version += "-other";
  Delta changed;
  EXPECT_EQ(shader.prepare(workload().scene).source, PrepareStats::Source::Built);
  EXPECT_EQ(changed.memory_hits(), 0u);
  EXPECT_EQ(changed.builds(), kPrograms);
}

TEST(DiskCache, BuildNonceBypassesTheDiskCache) {
  CacheDir cache;
  ShadeOptions o;
  o.build_nonce = 987654321u;
  shade_fresh();  // the shared kernels, which a nonce leaves alone, are in the cache now
  Delta d;
  shade_fresh(o);
  EXPECT_EQ(d.builds(), 1u);  // the scene's kernel, and only it
  EXPECT_EQ(d.stores(), 0u);
  for (const fs::path& f : entries(cache.path))
    EXPECT_EQ(key_of(read_bytes(f)).find("CLSHADE_BUILD_NONCE"), std::string::npos) << f;
}

// Entry files anywhere under `dir` (PoCL may keep its own cache there too, under HOME).
std::vector<fs::path> entries_under(const std::string& dir) {
  std::vector<fs::path> out;
  for (const auto& p : all_files(dir))
    if (p.filename().string().find(".clprog") != std::string::npos) out.push_back(p);
  return out;
}

TEST(DiskCache, OffWritesNothingAndReadsNothing) {
  const Shaded& reference = reference_output();
  test::TempDir tmp;
  // With "off" ignored, the entry would go to (and be read from) $XDG_CACHE_HOME/clshade.
  ScopedEnv xdg("XDG_CACHE_HOME", tmp.path().c_str());
  ScopedEnv home("HOME", tmp.path().c_str());
  {
    ScopedEnv unset("CLSHADE_CACHE_DIR", nullptr);
    shade_fresh();
    ASSERT_EQ(entries(tmp.file("clshade")).size(), kPrograms) << "the default location is not used";
  }
  const auto before = entries_under(tmp.path());
  const auto stamp = fs::last_write_time(before.at(0));
  ScopedEnv off("CLSHADE_CACHE_DIR", "off");
  Delta d;
  expect_same_bits(shade_fresh(), reference);
  EXPECT_EQ(d.loads(), 0u);
  EXPECT_EQ(d.builds(), kPrograms);
  EXPECT_EQ(d.stores(), 0u);
  EXPECT_EQ(entries_under(tmp.path()), before);
  EXPECT_EQ(fs::last_write_time(before.at(0)), stamp);

  fs::remove_all(tmp.file("clshade"));
  shade_fresh();
  EXPECT_TRUE(entries_under(tmp.path()).empty());
  EXPECT_FALSE(fs::exists(tmp.file("clshade")));
}

TEST(DiskCache, UnwritableDirectoryDoesNotFailShading) {
  const Shaded& reference = reference_output();
  test::TempDir tmp;
  // A path under a regular file can be created by nobody, root included.
  std::ofstream(tmp.file("file")) << "x";
  const std::string dir = tmp.file("file/cache");
  ScopedEnv env("CLSHADE_CACHE_DIR", dir.c_str());
  Delta d;
  Shaded s;
  ASSERT_NO_THROW(s = shade_fresh());
  expect_same_bits(s, reference);
  EXPECT_EQ(d.builds(), kPrograms);
  EXPECT_EQ(d.stores(), 0u);
  EXPECT_EQ(d.store_failures(), kPrograms);
  ASSERT_NO_THROW(shade_fresh()) << "nor a second time";
  EXPECT_TRUE(entries_under(tmp.path()).empty());
}

// Ways an entry can be wrong; each must be detected, rebuilt from source and rewritten valid.
enum class Damage {
  FlipBinaryBytes,
  FlipKeyByte,
  TruncateBinary,
  TruncateHeader,
  Empty,
  Garbage,
  OtherDriver,
  OtherDevice,
  NewerFormat,
  DriverRefusesBinary,
  PoclBundleWithoutItsProgram,
};

const char* damage_name(Damage d) {
  switch (d) {
    case Damage::FlipBinaryBytes:
      return "FlipBinaryBytes";
    case Damage::FlipKeyByte:
      return "FlipKeyByte";
    case Damage::TruncateBinary:
      return "TruncateBinary";
    case Damage::TruncateHeader:
      return "TruncateHeader";
    case Damage::Empty:
      return "Empty";
    case Damage::Garbage:
      return "Garbage";
    case Damage::OtherDriver:
      return "OtherDriver";
    case Damage::OtherDevice:
      return "OtherDevice";
    case Damage::NewerFormat:
      return "NewerFormat";
    case Damage::DriverRefusesBinary:
      return "DriverRefusesBinary";
    case Damage::PoclBundleWithoutItsProgram:
      return "PoclBundleWithoutItsProgram";
  }
  return "?";
}

// PoCL 3.1's bundle layout (format version 9), written out here from its pocl_binary.c rather
// than taken from host/lib/pocl_bundle.cpp: a 77-byte header whose u32 at byte 16 is the version,
// at 20 the kernel count and at 32 the root entry count; then each root entry's u64 size and
// bytes; then the kernel records.
constexpr std::size_t kPoclHeader = 77;
bool is_pocl_v9(const Bytes& b) {
  return b.size() > kPoclHeader && std::memcmp(b.data(), "poclbin", 8) == 0 && b[16] == 9 &&
         b[17] == 0 && b[18] == 0 && b[19] == 0;
}
std::uint64_t le64(const Bytes& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}
// The bundle as PoCL 3.1 writes it when program.bc is gone from its cache at the query: the
// first root entry's size 0 and its bytes left out.
Bytes without_program(const Bytes& bundle) {
  Bytes out(bundle.begin(), bundle.begin() + kPoclHeader);
  const std::size_t entry = static_cast<std::size_t>(le64(bundle, kPoclHeader));
  out.insert(out.end(), 8, 0);
  out.insert(out.end(), bundle.begin() + static_cast<std::ptrdiff_t>(kPoclHeader + 8 + entry),
             bundle.end());
  return out;
}

Bytes damaged(Damage d, const Bytes& file) {
  const std::string key = key_of(file);
  const std::size_t binary_at = 32 + key.size();
  Bytes f = file;
  std::mt19937 rng(7);
  switch (d) {
    case Damage::FlipBinaryBytes:
      for (std::size_t at : {binary_at, binary_at + (f.size() - binary_at) / 2, f.size() - 1})
        f[at] ^= 0xA5;
      break;
    case Damage::FlipKeyByte:
      f[32 + key.find("options") + 2] ^= 0x20;
      break;
    case Damage::TruncateBinary:
      f.resize(binary_at + (f.size() - binary_at) / 3);
      break;
    case Damage::TruncateHeader:
      f.resize(20);
      break;
    case Damage::Empty:
      f.clear();
      break;
    case Damage::Garbage:
      for (auto& b : f) b = static_cast<unsigned char>(rng());
      break;
    case Damage::OtherDriver:
      f = disk_cache::encode(
          replace_line(key, "driver", "0.0-another-driver"),
          Bytes(file.begin() + static_cast<std::ptrdiff_t>(binary_at), file.end()));
      break;
    case Damage::OtherDevice:
      f = disk_cache::encode(
          replace_line(key, "device", "another-device"),
          Bytes(file.begin() + static_cast<std::ptrdiff_t>(binary_at), file.end()));
      break;
    case Damage::NewerFormat:
      f[8] = static_cast<unsigned char>(disk_cache::kFormatVersion + 1);
      break;
    case Damage::DriverRefusesBinary: {
      // Checksum and key are right; only the driver can tell the binary is nonsense.
      Bytes junk(4096);
      for (auto& b : junk) b = static_cast<unsigned char>(rng());
      f = disk_cache::encode(key, junk);
      break;
    }
    case Damage::PoclBundleWithoutItsProgram:
      // Checksum and key are right; PoCL 3.1 itself aborts the process that loads this.
      f = disk_cache::encode(
          key, without_program(
                   Bytes(file.begin() + static_cast<std::ptrdiff_t>(binary_at), file.end())));
      break;
  }
  return f;
}

class DiskCacheDamage : public ::testing::TestWithParam<Damage> {};

TEST_P(DiskCacheDamage, IsDetectedRebuiltAndRewrittenValid) {
  const Shaded& reference = reference_output();
  CacheDir cache;
  shade_fresh();
  const auto files = entries(cache.path);
  ASSERT_EQ(files.size(), kPrograms);
  const fs::path scene_file = scene_entry(files);
  const Bytes good = read_bytes(scene_file);
  const std::string key = key_of(good);
  if (GetParam() == Damage::PoclBundleWithoutItsProgram &&
      !is_pocl_v9(Bytes(good.begin() + static_cast<std::ptrdiff_t>(32 + key.size()), good.end())))
    GTEST_SKIP() << "the device's driver does not write PoCL 3.1 bundles";
  write_bytes(scene_file, damaged(GetParam(), good));

  // The damaged entry is rebuilt; the other two load.
  Delta rebuild;
  Shaded s;
  ASSERT_NO_THROW(s = shade_fresh());
  expect_same_bits(s, reference);
  EXPECT_EQ(rebuild.rejected(), 1u);
  EXPECT_EQ(rebuild.loads(), kPrograms - 1);
  EXPECT_EQ(rebuild.builds(), 1u);
  EXPECT_EQ(rebuild.stores(), 1u);

  const Bytes rewritten = read_bytes(scene_file);
  std::string why;
  auto binary = disk_cache::decode(rewritten, key, &why);
  ASSERT_TRUE(binary) << "the entry was not rewritten valid: " << why;
  EXPECT_EQ(entries(cache.path).size(), kPrograms);

  Delta reload;
  expect_same_bits(shade_fresh(), reference);
  EXPECT_EQ(reload.loads(), kPrograms);
  EXPECT_EQ(reload.builds(), 0u);
}

INSTANTIATE_TEST_SUITE_P(
    DiskCache, DiskCacheDamage,
    ::testing::Values(Damage::FlipBinaryBytes, Damage::FlipKeyByte, Damage::TruncateBinary,
                      Damage::TruncateHeader, Damage::Empty, Damage::Garbage, Damage::OtherDriver,
                      Damage::OtherDevice, Damage::NewerFormat, Damage::DriverRefusesBinary,
                      Damage::PoclBundleWithoutItsProgram),
    [](const ::testing::TestParamInfo<Damage>& info) { return damage_name(info.param); });

pocl_bundle::Verdict check_copy(const Bytes& b, std::string* why = nullptr) {
  // A copy of exactly the bytes given, so that a read past their end is a sanitizer error.
  const std::unique_ptr<unsigned char[]> own(new unsigned char[b.size()]);
  if (!b.empty()) std::memcpy(own.get(), b.data(), b.size());
  return pocl_bundle::check(own.get(), b.size(), why);
}

// What the store and load paths ask of a bundle (host/lib/pocl_bundle.hpp), on the bundles a
// call stores: each is whole; without its program, cut short anywhere, or with no kernel it is
// broken; another format version, a short header or another driver's bytes are not judged.
TEST(PoclBundle, StoredBundlesAreWholeAndEveryCutOrEmptiedOneIsBroken) {
  CacheDir cache;
  shade_fresh();
  const auto files = entries(cache.path);
  ASSERT_EQ(files.size(), kPrograms);
  for (const fs::path& f : files) {
    const Bytes file = read_bytes(f);
    const Bytes bundle(file.begin() + static_cast<std::ptrdiff_t>(32 + key_of(file).size()),
                       file.end());
    if (!is_pocl_v9(bundle)) GTEST_SKIP() << "the device's driver does not write PoCL 3.1 bundles";
    std::string why;
    EXPECT_EQ(check_copy(bundle, &why), pocl_bundle::Verdict::Whole) << f << ": " << why;
    EXPECT_EQ(check_copy(without_program(bundle), &why), pocl_bundle::Verdict::Broken);
    EXPECT_NE(why.find("empty program entry"), std::string::npos) << why;
    // Every length inside the header's reach and near the end, and 64 spread between.
    std::vector<std::size_t> cuts;
    for (std::size_t n = 0; n < 256; ++n) cuts.push_back(n);
    for (std::size_t n = bundle.size() - 256; n < bundle.size(); ++n) cuts.push_back(n);
    for (std::size_t k = 1; k < 64; ++k) cuts.push_back(bundle.size() * k / 64);
    for (std::size_t n : cuts) {
      const Bytes cut(bundle.begin(), bundle.begin() + static_cast<std::ptrdiff_t>(n));
      EXPECT_EQ(check_copy(cut),
                n < kPoclHeader ? pocl_bundle::Verdict::Other : pocl_bundle::Verdict::Broken)
          << "cut to " << n << " of " << bundle.size() << " bytes";
    }
    Bytes no_kernel = bundle;
    std::fill(no_kernel.begin() + 20, no_kernel.begin() + 24, 0);
    EXPECT_EQ(check_copy(no_kernel), pocl_bundle::Verdict::Broken);
    Bytes other_version = bundle;
    other_version[16] = 10;
    EXPECT_EQ(check_copy(other_version), pocl_bundle::Verdict::Other);
  }
  EXPECT_EQ(check_copy(Bytes{'n', 'o', 't', ' ', 'p', 'o', 'c', 'l'}), pocl_bundle::Verdict::Other);
  EXPECT_EQ(check_copy(Bytes{}), pocl_bundle::Verdict::Other);
}

TEST(DiskCache, RacingStoresNeverShowAReaderAPartialEntry) {
  test::TempDir tmp;
  const std::string key = "clshade program cache 1\nrace\n";
  // Binaries of different lengths: a torn write would show as a size or checksum mismatch.
  std::vector<Bytes> candidates;
  for (int i = 0; i < 8; ++i)
    candidates.emplace_back(20000 + 3331 * i, static_cast<unsigned char>(i));
  std::atomic<int> writers_left{4};
  std::atomic<int> failed_stores{0}, invalid_loads{0}, foreign_loads{0}, loaded{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 40; ++i) {
        std::string why;
        if (!disk_cache::store(tmp.path(), key, candidates[(t + i) % candidates.size()], &why))
          ++failed_stores;
      }
      --writers_left;
    });
  }
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&] {
      while (writers_left > 0) {
        Bytes b;
        std::string why;
        switch (disk_cache::load(tmp.path(), key, b, &why)) {
          case disk_cache::LoadStatus::Invalid:
            ++invalid_loads;
            break;
          case disk_cache::LoadStatus::Loaded:
            ++loaded;
            if (std::find(candidates.begin(), candidates.end(), b) == candidates.end())
              ++foreign_loads;
            break;
          case disk_cache::LoadStatus::Missing:
            break;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failed_stores, 0);
  EXPECT_EQ(invalid_loads, 0);
  EXPECT_EQ(foreign_loads, 0);
  EXPECT_GT(loaded, 0);
  const auto files = all_files(tmp.path());
  ASSERT_EQ(files.size(), 1u) << "temporary files left behind";
  EXPECT_TRUE(disk_cache::decode(read_bytes(files[0]), key, nullptr));
}

TEST(DiskCache, AStoreRemovesTemporaryFilesThatNoWriterCanStillOwn) {
  test::TempDir tmp;
  // Left by writers killed before their rename: one long ago, one possibly still writing.
  const std::string old_tmp = tmp.file("0123456789abcdef.clprog.tmp-1-2-3-4");
  const std::string new_tmp = tmp.file("fedcba9876543210.clprog.tmp-5-6-7-8");
  const std::string other = tmp.file("notes.txt");
  for (const auto& p : {old_tmp, new_tmp, other}) std::ofstream(p) << "partial";
  fs::last_write_time(old_tmp, fs::file_time_type::clock::now() - std::chrono::hours(3));
  fs::last_write_time(other, fs::file_time_type::clock::now() - std::chrono::hours(3));
  std::string why;
  ASSERT_TRUE(disk_cache::store(tmp.path(), "key\n", Bytes(100, 1), &why)) << why;
  EXPECT_FALSE(fs::exists(old_tmp));
  EXPECT_TRUE(fs::exists(new_tmp));
  EXPECT_TRUE(fs::exists(other)) << "only the cache's own temporary files are removed";
}

TEST(DiskCache, TwoContextsBuildingTheSameProgramAtOnceLeaveAValidEntry) {
  const Shaded& reference = reference_output();
  CacheDir cache;
  std::atomic<int> ready{0};
  Shaded results[2];
  std::string errors[2];
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      ++ready;
      while (ready < 2) std::this_thread::yield();
      try {
        results[t] = shade_fresh();
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int t = 0; t < 2; ++t) {
    ASSERT_TRUE(errors[t].empty()) << errors[t];
    expect_same_bits(results[t], reference);
  }
  ASSERT_EQ(all_files(cache.path).size(), kPrograms) << "temporary files left behind";
  const auto files = entries(cache.path);
  ASSERT_EQ(files.size(), kPrograms);
  for (const fs::path& f : files) {
    const Bytes file = read_bytes(f);
    EXPECT_TRUE(disk_cache::decode(file, key_of(file), nullptr)) << f;
  }
  Delta reload;
  expect_same_bits(shade_fresh(), reference);
  EXPECT_EQ(reload.loads(), kPrograms);
}

}  // namespace
}  // namespace clshade
