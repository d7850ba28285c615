#include "bench_scene.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace clshade::bench {
namespace {

constexpr std::uint64_t kSampleSeed = 0x636c7368616465ull;  // "clshade"
// One stream per light type, so that adding spot lights does not move the point lights.
constexpr std::uint64_t kPointSeed = 101, kSpotSeed = 202, kDirectionalSeed = 303;

const Vec3 kCubeCentre{0.5f, 0.5f, 0.5f};

Vec3 around_cube(Rng& rng, float r_min, float r_max) {
  const Vec3 d = rng.unit_vector();
  const float r = rng.uniform(r_min, r_max);
  return Vec3{kCubeCentre[0] + r * d[0], kCubeCentre[1] + r * d[1], kCubeCentre[2] + r * d[2]};
}

Vec3 light_colour(Rng& rng) {
  return Vec3{rng.uniform(0.5f, 1.0f), rng.uniform(0.5f, 1.0f), rng.uniform(0.5f, 1.0f)};
}

}  // namespace

std::string LightMix::describe() const {
  std::ostringstream os;
  const char* sep = "";
  const std::pair<const char*, unsigned> parts[] = {
      {"point", point}, {"spot", spot}, {"directional", directional}};
  for (const auto& [name, n] : parts) {
    if (n == 0) continue;
    os << sep << name << '=' << n;
    sep = ",";
  }
  return os.str();
}

LightMix parse_light_mix(const std::string& text) {
  LightMix mix{0, 0, 0};
  bool seen[3] = {false, false, false};
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("'" + item + "' is not TYPE=COUNT (e.g. point=8)");
    const std::string type = item.substr(0, eq), count = item.substr(eq + 1);
    char* end = nullptr;
    const long n = std::strtol(count.c_str(), &end, 10);
    if (count.empty() || *end != '\0' || n < 0 || n > 1024)
      throw std::invalid_argument("light count '" + count + "' is not an integer in [0, 1024]");
    int slot = type == "point" ? 0 : type == "spot" ? 1 : type == "directional" ? 2 : -1;
    if (slot < 0)
      throw std::invalid_argument("unknown light type '" + type +
                                  "' (use point, spot or directional)");
    if (seen[slot]) throw std::invalid_argument("light type '" + type + "' given twice");
    seen[slot] = true;
    (slot == 0 ? mix.point : slot == 1 ? mix.spot : mix.directional) = static_cast<unsigned>(n);
  }
  if (mix.total() == 0) throw std::invalid_argument("the light mix has no lights");
  return mix;
}

Scene make_bench_scene(const LightMix& mix, float shininess, SpecularModel model) {
  SceneDesc d;
  d.eye = Vec3{0.0f, 1.0f, 5.0f};
  d.ambient = Vec3{0.2f, 0.2f, 0.2f};
  d.specular_model = model;
  d.clamp = false;  // errors are measured on the linear HDR values
  Material m;
  m.name = "bench";
  m.ambient = Vec3{0.1f, 0.1f, 0.1f};
  m.diffuse = Vec3{0.7f, 0.2f, 0.2f};
  m.specular = Vec3{0.5f, 0.5f, 0.5f};
  m.shininess = shininess;
  d.materials.push_back(m);

  Rng point_rng(kPointSeed);
  for (unsigned i = 0; i < mix.point; ++i) {
    Light l;
    l.type = LightType::Point;
    l.position = around_cube(point_rng, 1.0f, 2.5f);
    l.color = light_colour(point_rng);
    l.ambient = Vec3{0.02f, 0.02f, 0.02f};
    l.attenuation = Vec3{1.0f, 0.1f, 0.01f};
    d.lights.push_back(l);
  }
  Rng spot_rng(kSpotSeed);
  for (unsigned i = 0; i < mix.spot; ++i) {
    Light l;
    l.type = LightType::Spot;
    l.position = around_cube(spot_rng, 1.5f, 3.0f);
    // Aimed at a random point of the cube, so each cone covers a different part of it.
    const Vec3 target{spot_rng.uniform(), spot_rng.uniform(), spot_rng.uniform()};
    l.direction =
        Vec3{target[0] - l.position[0], target[1] - l.position[1], target[2] - l.position[2]};
    l.cutoff = spot_rng.uniform(25.0f, 50.0f);
    l.exponent = spot_rng.uniform(2.0f, 20.0f);
    l.color = light_colour(spot_rng);
    l.ambient = Vec3{0.02f, 0.02f, 0.02f};
    l.attenuation = Vec3{1.0f, 0.1f, 0.01f};
    d.lights.push_back(l);
  }
  Rng dir_rng(kDirectionalSeed);
  for (unsigned i = 0; i < mix.directional; ++i) {
    Light l;
    l.type = LightType::Directional;
    Vec3 v = dir_rng.unit_vector();
    v[1] = -std::fabs(v[1]) - 0.5f;  // from above, so most of the cube's top faces are lit
    l.direction = v;
    l.color = light_colour(dir_rng);
    l.ambient = Vec3{0.02f, 0.02f, 0.02f};
    d.lights.push_back(l);
  }
  return Scene(std::move(d));
}

void AlignedFloats::Free::operator()(float* p) const { std::free(p); }

AlignedFloats::AlignedFloats(std::size_t count) : count_(count) {
  const std::size_t bytes = ((count * sizeof(float) + 127) / 128) * 128;
  void* p = std::aligned_alloc(128, bytes == 0 ? 128 : bytes);
  if (p == nullptr) throw std::bad_alloc();
  data_.reset(static_cast<float*>(p));
}

Samples BenchSamples::view(std::size_t first, std::size_t n) const {
  Samples s;
  s.positions = Vec3Input::planar(px.data() + first, py.data() + first, pz.data() + first, n);
  s.normals = Vec3Input::planar(nx.data() + first, ny.data() + first, nz.data() + first, n);
  return s;
}

const float* BenchSamples::plane(int i) const {
  const AlignedFloats* planes[6] = {&px, &py, &pz, &nx, &ny, &nz};
  return planes[i]->data();
}

BenchSamples make_bench_samples(std::size_t count) {
  BenchSamples s;
  s.count = count;
  s.px = AlignedFloats(count);
  s.py = AlignedFloats(count);
  s.pz = AlignedFloats(count);
  s.nx = AlignedFloats(count);
  s.ny = AlignedFloats(count);
  s.nz = AlignedFloats(count);
  Rng rng(kSampleSeed);
  for (std::size_t i = 0; i < count; ++i) {
    s.px[i] = rng.uniform();
    s.py[i] = rng.uniform();
    s.pz[i] = rng.uniform();
    const Vec3 n = rng.unit_vector();
    s.nx[i] = n[0];
    s.ny[i] = n[1];
    s.nz[i] = n[2];
  }
  return s;
}

}  // namespace clshade::bench
