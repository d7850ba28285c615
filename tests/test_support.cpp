#include "test_support.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/glm.hpp>
#include <memory>

namespace clshade::test {

namespace {

std::unique_ptr<Context>& shared_context() {
  static std::unique_ptr<Context> context;
  return context;
}

// Closes the shared context after the last test, while OpenCL is still fully alive (static
// destructors at exit run after the driver may have started tearing itself down).
class SharedContextEnvironment : public testing::Environment {
 public:
  void TearDown() override { shared_context().reset(); }
};
[[maybe_unused]] testing::Environment* const kSharedContextEnvironment =
    testing::AddGlobalTestEnvironment(new SharedContextEnvironment);

}  // namespace

Context& context() {
  std::unique_ptr<Context>& c = shared_context();
  if (!c) c = std::make_unique<Context>();
  return *c;
}

namespace {
float uniform(std::mt19937& rng, float lo, float hi) {
  return std::uniform_real_distribution<float>(lo, hi)(rng);
}
Vec3 uniform3(std::mt19937& rng, float lo, float hi) {
  return {uniform(rng, lo, hi), uniform(rng, lo, hi), uniform(rng, lo, hi)};
}
glm::dvec3 d3(const Vec3& v) { return {v[0], v[1], v[2]}; }
}  // namespace

Scene random_scene(std::mt19937& rng, const SceneRecipe& r) {
  SceneDesc d;
  d.eye = uniform3(rng, -4.0f, 4.0f);
  d.eye[2] = uniform(rng, 3.0f, 6.0f);
  d.ambient = uniform3(rng, 0.0f, 0.1f);
  d.specular_model = r.model;
  d.clamp = r.clamp;
  for (int i = 0; i < std::max(1, r.materials); ++i) {
    Material m;
    m.name = "m" + std::to_string(i);
    m.ambient = uniform3(rng, 0.0f, 0.3f);
    m.diffuse = uniform3(rng, 0.0f, 1.0f);
    m.specular = uniform3(rng, 0.0f, 1.0f);
    m.emission = (i % 3 == 2) ? uniform3(rng, 0.0f, 0.2f) : Vec3{0, 0, 0};
    m.shininess = uniform(rng, 1.0f, r.max_shininess);
    d.materials.push_back(m);
  }
  auto attenuation = [&](int k) -> Vec3 {
    switch (k % 4) {
      case 0:
        return {0.0f, 0.0f, 1.0f};  // inverse square
      case 1:
        return {1.0f, 0.0f, 0.0f};  // constant
      case 2:
        return {0.5f, uniform(rng, 0.1f, 1.0f), 0.0f};  // linear
      default:
        return {1.0f, uniform(rng, 0.0f, 0.5f), uniform(rng, 0.0f, 0.2f)};
    }
  };
  for (int i = 0; i < r.directional; ++i) {
    Light l;
    l.type = LightType::Directional;
    l.direction = uniform3(rng, -1.0f, 1.0f);
    l.color = uniform3(rng, 0.0f, 1.5f);
    l.ambient = uniform3(rng, 0.0f, 0.1f);
    d.lights.push_back(l);
  }
  for (int i = 0; i < r.point; ++i) {
    Light l;
    l.type = LightType::Point;
    l.position = uniform3(rng, -3.0f, 3.0f);
    l.color = uniform3(rng, 0.0f, 8.0f);
    l.ambient = (i % 2) ? uniform3(rng, 0.0f, 0.1f) : Vec3{0, 0, 0};
    l.attenuation = attenuation(i);
    d.lights.push_back(l);
  }
  for (int i = 0; i < r.spot; ++i) {
    Light l;
    l.type = LightType::Spot;
    l.position = uniform3(rng, -3.0f, 3.0f);
    // Aim roughly at the sample cube so that cones cover some samples and miss others.
    Vec3 target = uniform3(rng, -0.5f, 0.5f);
    l.direction = {target[0] - l.position[0], target[1] - l.position[1], target[2] - l.position[2]};
    l.color = uniform3(rng, 0.0f, 12.0f);
    l.attenuation = attenuation(i + 1);
    l.cutoff = (i % 4 == 3) ? 180.0f : uniform(rng, 10.0f, 80.0f);
    l.exponent = uniform(rng, 0.0f, r.max_spot_exponent);
    d.lights.push_back(l);
  }
  return Scene(d);
}

SampleBuffer random_samples(std::mt19937& rng, std::size_t n, int materials) {
  SampleBuffer s;
  s.resize(n);
  std::normal_distribution<float> gauss;
  for (std::size_t i = 0; i < n; ++i) {
    s.px[i] = uniform(rng, -1.0f, 1.0f);
    s.py[i] = uniform(rng, -1.0f, 1.0f);
    s.pz[i] = uniform(rng, -1.0f, 1.0f);
    glm::vec3 dir;
    do {
      dir = {gauss(rng), gauss(rng), gauss(rng)};
    } while (glm::length(dir) < 1e-3f);
    dir = glm::normalize(dir) * uniform(rng, 0.5f, 2.0f);
    s.nx[i] = dir.x;
    s.ny[i] = dir.y;
    s.nz[i] = dir.z;
  }
  if (materials > 0) {
    s.material.resize(n);
    std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(materials - 1));
    for (auto& m : s.material) m = pick(rng);
  }
  return s;
}

std::vector<double> term_magnitude(const Scene& scene, const SampleBuffer& s) {
  std::vector<double> out(3 * s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.mask.empty() && s.mask[i] == 0) continue;  // background: exactly 0
    const Material& m = scene.materials()[s.material.empty() ? 0 : s.material[i]];
    const glm::dvec3 v(s.px[i], s.py[i], s.pz[i]);
    glm::dvec3 total = d3(m.emission) + d3(m.ambient) * d3(scene.ambient());
    for (const Light& l : scene.lights()) {
      double att = 1.0;
      if (l.type != LightType::Directional) {
        const double dist = glm::length(d3(l.position) - v);
        att = 1.0 /
              std::max(l.attenuation[0] + l.attenuation[1] * dist + l.attenuation[2] * dist * dist,
                       1.17549435e-38);
      }
      total +=
          att * (d3(m.ambient) * d3(l.ambient) + d3(l.color) * (d3(m.diffuse) + d3(m.specular)));
    }
    for (int c = 0; c < 3; ++c) out[3 * i + c] = total[c];
  }
  return out;
}

double largest_exponent(const Scene& scene) {
  double p = 0;
  for (const auto& m : scene.materials()) p = std::max<double>(p, m.shininess);
  for (const auto& l : scene.lights())
    if (l.type == LightType::Spot && l.cutoff != 180.0f) p = std::max<double>(p, l.exponent);
  return p;
}

double discontinuity_margin(const Scene& scene, const SampleBuffer& s, std::size_t i) {
  if (!s.mask.empty() && s.mask[i] == 0) return 1e300;
  const glm::dvec3 v(s.px[i], s.py[i], s.pz[i]);
  const glm::dvec3 n = glm::normalize(glm::dvec3(s.nx[i], s.ny[i], s.nz[i]));
  double margin = 1e300;
  for (const Light& l : scene.lights()) {
    glm::dvec3 L = l.type == LightType::Directional ? -glm::normalize(d3(l.direction))
                                                    : glm::normalize(d3(l.position) - v);
    margin = std::min(margin, std::abs(glm::dot(n, L)));
    if (l.type == LightType::Spot && l.cutoff != 180.0f) {
      const double cs = -glm::dot(L, glm::normalize(d3(l.direction)));
      margin = std::min(margin, std::abs(cs - std::cos(l.cutoff * M_PI / 180.0)));
    }
  }
  return margin;
}

TempDir::TempDir() {
  static std::mt19937_64 rng(std::random_device{}());
  namespace fs = std::filesystem;
  for (;;) {
    fs::path p = fs::temp_directory_path() / ("clshade-test-" + std::to_string(rng()));
    if (fs::create_directory(p)) {
      path_ = p.string();
      return;
    }
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::vector<std::string> TempDir::entries() const {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(path_))
    names.push_back(e.path().filename().string());
  return names;
}

CliRun run_cli(const std::string& args, const std::string& env) {
  CliRun r;
  r.code = run_command(env + " " + CLSHADE_CLI_PATH + " " + args, &r.output);
  return r;
}

int run_command(const std::string& command, std::string* output) {
  std::string full = command + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf;
  std::string text;
  std::size_t got;
  while ((got = fread(buf.data(), 1, buf.size(), pipe)) > 0) text.append(buf.data(), got);
  int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int Image::channel(const std::string& name) const {
  auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

Image read_image(const std::string& path) {
  Image img;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    ADD_FAILURE() << "cannot read " << path << ": " << OIIO::geterror();
    return img;
  }
  const OIIO::ImageSpec& spec = in->spec();
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.nchannels;
  img.names = spec.channelnames;
  img.pixels.resize(static_cast<std::size_t>(img.width) * img.height * img.channels);
  EXPECT_TRUE(in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()));
  return img;
}

ScopedEnv::ScopedEnv(const char* name, const char* value) : name_(name) {
  if (const char* old = std::getenv(name)) {
    had_ = true;
    old_ = old;
  }
  if (value)
    setenv(name, value, 1);
  else
    unsetenv(name);
}

ScopedEnv::~ScopedEnv() {
  if (had_)
    setenv(name_.c_str(), old_.c_str(), 1);
  else
    unsetenv(name_.c_str());
}

}  // namespace clshade::test
