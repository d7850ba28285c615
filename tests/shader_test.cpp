// The OpenCL kernels against the double-precision scalar reference, on seeded random scenes.
#include "clshade/shader.hpp"

#include <CL/cl_half.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>

#include "clshade/errors.hpp"
#include "clshade/reference.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

using test::SceneRecipe;

Context& context() { return test::context(); }

struct Case {
  Precision precision;
  KernelShape shape;
  unsigned width;
};

std::string case_name(const testing::TestParamInfo<Case>& info) {
  return std::string(to_string(info.param.precision)) + "_" + to_string(info.param.shape) +
         (info.param.width ? std::to_string(info.param.width) : "");
}

class ShaderAgainstReference : public testing::TestWithParam<Case> {
 protected:
  ShadeOptions options() const {
    ShadeOptions o;
    o.precision = GetParam().precision;
    o.shape = GetParam().shape;
    o.vector_width = GetParam().width;
    return o;
  }

  // The documented bound of each precision mode (docs/NUMERICS.md), per output channel, where
  // ref is the double reference on the same float32 inputs:
  //   reference: 1e-12 relative to the magnitude of the terms (test::term_magnitude); the
  //              final sum may cancel nothing, but tiny powers carry relative rounding noise;
  //   precise:   64 * 2^-23 * (1 + p) * |ref| + 2^-24, p the largest shininess or spot exponent;
  //   fast:      1/1024 absolute for ref in [0, 1], 1e-3 relative above.
  //   lights with a range add 32 * 2^-24 times the term magnitude (without the window) in the
  //   float modes: the window's relative condition number grows without bound at the range,
  //   so its error is relative to the light's unwindowed term (docs/NUMERICS.md).
  double tolerance(const Scene& scene, double ref, double magnitude) const {
    bool ranged = false;
    for (const auto& l : scene.lights()) ranged = ranged || l.range > 0.0f;
    const double window = ranged ? 32.0 * std::ldexp(1.0, -24) * magnitude : 0.0;
    switch (GetParam().precision) {
      case Precision::Reference:
        return 1e-12 * magnitude + 1e-300;
      case Precision::Precise: {
        double p = 0;
        for (const auto& m : scene.materials()) p = std::max<double>(p, m.shininess);
        for (const auto& l : scene.lights()) p = std::max<double>(p, l.exponent);
        return 64.0 * std::ldexp(1.0, -23) * (1.0 + p) * std::abs(ref) + std::ldexp(1.0, -24) +
               window;
      }
      case Precision::Fast:
        return (std::abs(ref) <= 1.0 ? 1.0 / 1024.0 : 1e-3 * std::abs(ref)) + window;
    }
    return 0;
  }

  // Shades `samples` on the device and with the reference; compares every channel of the
  // beauty and of the three separate terms.
  void check(const Scene& scene, const SampleBuffer& samples, const Samples& view) {
    const std::size_t n = samples.size();
    std::vector<float> rgb(3 * n), amb(3 * n), dif(3 * n), spe(3 * n);
    Outputs out;
    out.rgb = rgb;
    out.ambient = amb;
    out.diffuse = dif;
    out.specular = spe;
    std::vector<double> rgb_double;
    if (GetParam().precision == Precision::Reference) {
      rgb_double.resize(3 * n);
      out.rgb_double = rgb_double;
    }
    Shader shader(context());
    ShadeStats stats = shader.shade(scene, view, out, options());
    EXPECT_EQ(stats.samples, n);

    std::vector<double> ref(3 * n), ref_amb(3 * n), ref_dif(3 * n), ref_spe(3 * n);
    shade_reference(scene, view, ref.data(), ref_amb.data(), ref_dif.data(), ref_spe.data());
    const std::vector<double> mag = test::term_magnitude(scene, samples);

    std::size_t ambiguous = 0, failures = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // Within rounding of a discontinuity (n.L = 0, a cone's edge) float and double may
      // legitimately disagree; such samples are rare and counted below.
      if (test::discontinuity_margin(scene, samples, i) < 1e-5) {
        ++ambiguous;
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = 3 * i + c;
        const double got = rgb_double.empty() ? rgb[k] : rgb_double[k];
        struct {
          const char* name;
          double got, want;
        } checks[] = {{"rgb", got, ref[k]},
                      {"ambient", amb[k], ref_amb[k]},
                      {"diffuse", dif[k], ref_dif[k]},
                      {"specular", spe[k], ref_spe[k]}};
        for (const auto& ch : checks) {
          double t = tolerance(scene, ch.want, mag[k]);
          // The separate float outputs are rounded to float even in reference precision.
          if (ch.name[0] != 'r' || rgb_double.empty()) t = std::max(t, 1e-7 * std::abs(ch.want));
          if (!(std::abs(ch.got - ch.want) <= t) && failures++ < 10) {
            ADD_FAILURE() << ch.name << " of sample " << i << " channel " << c << ": device "
                          << ch.got << ", reference " << ch.want << ", |diff| "
                          << std::abs(ch.got - ch.want) << " > tolerance " << t;
          }
        }
      }
    }
    EXPECT_EQ(failures, 0u);
    EXPECT_LE(ambiguous, n / 10 + 2) << "too many samples near a discontinuity to be a fair test";
  }

  void check_recipe(unsigned seed, const SceneRecipe& recipe, std::size_t n) {
    std::mt19937 rng(seed);
    Scene scene = test::random_scene(rng, recipe);
    SampleBuffer samples =
        test::random_samples(rng, n, recipe.materials > 1 ? recipe.materials : 0);
    check(scene, samples, samples.view());
  }
};

// n = 1003 is not a multiple of any vector width: the vector kernel shades 1000 or 992 samples
// and the scalar kernel the tail.
constexpr std::size_t kSamples = 1003;

TEST_P(ShaderAgainstReference, DirectionalLightsAlone) { check_recipe(1, {3, 0, 0}, kSamples); }

TEST_P(ShaderAgainstReference, PointLightsAloneWithEveryAttenuationForm) {
  check_recipe(2, {0, 8, 0}, kSamples);
}

TEST_P(ShaderAgainstReference, SpotLightsAlone) { check_recipe(3, {0, 0, 8}, kSamples); }

TEST_P(ShaderAgainstReference, MixedLightsPhong) {
  check_recipe(4, {2, 3, 3, SpecularModel::Phong}, kSamples);
}

TEST_P(ShaderAgainstReference, MixedLightsBlinn) {
  check_recipe(5, {2, 3, 3, SpecularModel::Blinn}, kSamples);
}

TEST_P(ShaderAgainstReference, PerSampleMaterialsWith32BitIndices) {
  check_recipe(6, {1, 2, 2, SpecularModel::Phong, false, 7}, kSamples);
}

TEST_P(ShaderAgainstReference, PerSampleMaterialsWith16BitIndices) {
  std::mt19937 rng(7);
  Scene scene = test::random_scene(rng, {1, 2, 2, SpecularModel::Blinn, false, 5});
  SampleBuffer samples = test::random_samples(rng, kSamples, 5);
  std::vector<std::uint16_t> idx(samples.material.begin(), samples.material.end());
  Samples view = samples.view();
  view.material_u32 = nullptr;
  view.material_u16 = idx.data();
  check(scene, samples, view);
}

TEST_P(ShaderAgainstReference, ClampOn) {
  check_recipe(8, {2, 3, 3, SpecularModel::Phong, true, 3}, kSamples);
}

TEST_P(ShaderAgainstReference, InterleavedXyzwInputs) {
  std::mt19937 rng(9);
  Scene scene = test::random_scene(rng, {1, 2, 2});
  SampleBuffer samples = test::random_samples(rng, kSamples, 0);
  std::vector<float> pos(4 * kSamples), nrm(3 * kSamples);
  for (std::size_t i = 0; i < kSamples; ++i) {
    pos[4 * i + 0] = samples.px[i];
    pos[4 * i + 1] = samples.py[i];
    pos[4 * i + 2] = samples.pz[i];
    pos[4 * i + 3] = 1.0f;
    nrm[3 * i + 0] = samples.nx[i];
    nrm[3 * i + 1] = samples.ny[i];
    nrm[3 * i + 2] = samples.nz[i];
  }
  Samples view;
  view.positions = Vec3Input::interleaved(pos, 4);
  view.normals = Vec3Input::interleaved(nrm, 3);
  check(scene, samples, view);
}

TEST_P(ShaderAgainstReference, MaskedSamplesAreZero) {
  std::mt19937 rng(10);
  Scene scene = test::random_scene(rng, {1, 2, 2});
  SampleBuffer samples = test::random_samples(rng, kSamples, 0);
  samples.mask.resize(kSamples);
  for (std::size_t i = 0; i < kSamples; ++i) samples.mask[i] = (i % 3) ? 1 : 0;
  // Background samples may hold anything, NaN included: they are neither shaded nor rejected.
  samples.px[0] = std::numeric_limits<float>::quiet_NaN();
  check(scene, samples, samples.view());
}

TEST_P(ShaderAgainstReference, ManyLights) { check_recipe(11, {8, 600, 416}, 67); }

// Point and spot lights in [-3, 3]^3 with ranges from 1 to 5 over samples in [-1, 1]^3, so
// that samples lie inside, near and beyond the window's edge of each.
TEST_P(ShaderAgainstReference, PointAndSpotLightsWithRanges) {
  std::mt19937 rng(23);
  SceneDesc d = test::random_scene(rng, {1, 24, 24}).desc();
  std::uniform_real_distribution<float> range(1.0f, 5.0f);
  for (Light& l : d.lights)
    if (l.type != LightType::Directional) l.range = range(rng);
  const Scene scene(d);
  const SampleBuffer samples = test::random_samples(rng, kSamples, 0);
  check(scene, samples, samples.view());
}

// Blinn with the light almost straight behind a back-facing sample as seen from the eye
// (L ~ -e, n.e < 0 < n.L): |L + e| runs from 0.02 to 0.27 across the samples. The half-vector is
// computed from the components of L + e; the older 1 + 2 L.e + 1 and n.L + n.e cancelled here and
// missed the precise bound by up to 15 times.
TEST_P(ShaderAgainstReference, BlinnWithTheLightNearlyOppositeTheEye) {
  SceneDesc d;
  d.eye = {0.0f, 0.0f, 5.0f};
  d.specular_model = SpecularModel::Blinn;
  Material m;
  m.name = "gloss";
  m.diffuse = {0.5f, 0.5f, 0.5f};
  m.specular = {1.0f, 0.8f, 0.6f};
  m.shininess = 16.6555f;
  d.materials = {m};
  Light l;
  l.type = LightType::Point;
  l.position = {0.0f, 0.0f, -3.0f};
  l.attenuation = {1.0f, 0.0f, 0.0f};
  l.color = {3.0f, 4.0f, 0.3f};
  d.lights = {l};
  const Scene scene(d);
  SampleBuffer samples;
  const std::size_t n = 257;
  samples.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float t = static_cast<float>(i) / (n - 1);
    samples.px[i] = 0.04f + 0.46f * t;  // |L + e| ~ 0.53 x
    samples.py[i] = 0.01f * std::sin(40.0f * t);
    samples.pz[i] = 0.0f;
    samples.nx[i] = -1.0f;
    samples.ny[i] = 0.05f * std::cos(30.0f * t);
    samples.nz[i] = -0.3f;
  }
  check(scene, samples, samples.view());
}

TEST_P(ShaderAgainstReference, SceneWithoutLightsGivesAmbientAndEmission) {
  check_recipe(12, {0, 0, 0, SpecularModel::Phong, false, 3}, kSamples);
}

INSTANTIATE_TEST_SUITE_P(AllPrecisionsAndShapes, ShaderAgainstReference,
                         testing::Values(Case{Precision::Precise, KernelShape::Vector, 0},
                                         Case{Precision::Precise, KernelShape::Vector, 4},
                                         Case{Precision::Precise, KernelShape::Vector, 16},
                                         Case{Precision::Precise, KernelShape::Vector, 32},
                                         Case{Precision::Fast, KernelShape::Vector, 32},
                                         Case{Precision::Precise, KernelShape::Scalar, 0},
                                         Case{Precision::Fast, KernelShape::Vector, 0},
                                         Case{Precision::Fast, KernelShape::Scalar, 0},
                                         Case{Precision::Reference, KernelShape::Vector, 0},
                                         Case{Precision::Reference, KernelShape::Scalar, 0}),
                         case_name);

// Bad samples are rejected before anything is written to the outputs.
class ShaderRejects : public testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(20);
    scene_ =
        std::make_unique<Scene>(test::random_scene(rng, {1, 1, 1, SpecularModel::Phong, false, 2}));
    samples_ = test::random_samples(rng, 40, 2);
    rgb_.assign(3 * 40, -7.0f);
    out_.rgb = rgb_;
  }
  void expect_rejected(const Samples& view, const std::string& fragment) {
    Shader shader(context());
    try {
      shader.shade(*scene_, view, out_);
      ADD_FAILURE() << "expected InputError containing '" << fragment << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
    for (float v : rgb_) ASSERT_EQ(v, -7.0f) << "output was written despite the error";
  }
  std::unique_ptr<Scene> scene_;
  SampleBuffer samples_;
  std::vector<float> rgb_;
  Outputs out_;
};

TEST_F(ShaderRejects, MaterialIndexBeyondTheTable) {
  samples_.material[17] = 2;
  expect_rejected(samples_.view(), "sample 17: material index 2 is beyond the scene's 2 materials");
}

TEST_F(ShaderRejects, MismatchedArrayLengths) {
  Samples view = samples_.view();
  view.normals.count = 39;
  expect_rejected(view, "mismatched lengths: positions 40, normals 39");
  view = samples_.view();
  view.material_count = 12;
  expect_rejected(view, "material indices 12");
}

// An output array shorter than 3 floats per sample would be written past its end.
TEST_F(ShaderRejects, OutputArrayTooShortIsNamedWithTheLengthItNeeds) {
  out_.rgb = Span<float>(rgb_.data(), 40);  // 40 floats, not 3 x 40
  expect_rejected(samples_.view(), "Outputs::rgb holds 40 floats; this call needs 120");
  std::vector<float> short_ambient(3 * 39, -7.0f);
  out_.rgb = rgb_;
  out_.ambient = short_ambient;
  expect_rejected(samples_.view(), "Outputs::ambient holds 117 floats; this call needs 120");
  for (float v : short_ambient) ASSERT_EQ(v, -7.0f);
}

TEST_F(ShaderRejects, NonFinitePositionsAndNormalsWithCountAndFirstIndex) {
  samples_.py[5] = std::numeric_limits<float>::infinity();
  samples_.nz[30] = std::numeric_limits<float>::quiet_NaN();
  expect_rejected(samples_.view(),
                  "2 samples have non-finite positions or normals; the first is sample 5");
}

// Interleaved inputs are scanned in place, by layout: packed xyz (a flat pass over the words),
// a wider stride with a mask, and an unaligned stride (sample by sample). Each must find the
// same non-finite samples as the planar scan, and leave masked ones alone.
TEST_F(ShaderRejects, NonFiniteInterleavedSamplesInEveryLayout) {
  const std::size_t n = samples_.size();
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t stride : {12u, 16u, 13u}) {
    SCOPED_TRACE("stride " + std::to_string(stride));
    // One spare byte in front, so that stride 13 starts unaligned too.
    std::vector<unsigned char> pos(1 + stride * n), nrm(1 + stride * n);
    const std::size_t base = stride % 4 ? 1 : 0;
    auto put = [&](std::vector<unsigned char>& a, std::size_t i, const float xyz[3]) {
      std::memcpy(a.data() + base + i * stride, xyz, 12);
    };
    for (std::size_t i = 0; i < n; ++i) {
      const float p[3] = {samples_.px[i], samples_.py[i], samples_.pz[i]};
      const float q[3] = {samples_.nx[i], samples_.ny[i], samples_.nz[i]};
      put(pos, i, p);
      put(nrm, i, q);
    }
    const float bad_position[3] = {0.5f, inf, 0.5f}, bad_normal[3] = {0, 0, nan};
    put(pos, 9, bad_position);
    put(nrm, 33, bad_normal);
    Samples view = samples_.view();
    view.positions =
        Vec3Input::interleaved(reinterpret_cast<const float*>(pos.data() + base), n, stride);
    view.normals =
        Vec3Input::interleaved(reinterpret_cast<const float*>(nrm.data() + base), n, stride);
    expect_rejected(view, "2 samples have non-finite positions or normals; the first is sample 9");
    // Masked out, the same samples are background and the call shades.
    std::vector<std::uint8_t> mask(n, 1);
    mask[9] = mask[33] = 0;
    view.mask = mask.data();
    view.mask_count = n;
    Shader shader(context());
    EXPECT_NO_THROW(shader.shade(*scene_, view, out_));
    EXPECT_EQ(rgb_[3 * 9], 0.0f);
    EXPECT_TRUE(std::isfinite(rgb_[3 * 10]));
    rgb_.assign(3 * n, -7.0f);
    out_.rgb = rgb_;
  }
}

TEST_F(ShaderRejects, MissingOutputArray) {
  out_.rgb = {};
  Shader shader(context());
  EXPECT_THROW(shader.shade(*scene_, samples_.view(), out_), InputError);
}

TEST(Shader, ZeroSamplesIsANoOp) {
  std::mt19937 rng(21);
  Scene scene = test::random_scene(rng, {});
  Shader shader(context());
  ShadeStats stats = shader.shade(scene, Samples{}, Outputs{});
  EXPECT_EQ(stats.samples, 0u);
}

TEST(Shader, RebuildsNothingWhenOnlyLightValuesChange) {
  // Moving or recolouring lights changes buffer contents, never the program.
  std::mt19937 rng(22);
  Scene scene = test::random_scene(rng, {1, 2, 1});
  SampleBuffer samples = test::random_samples(rng, 64, 0);
  std::vector<float> rgb(3 * 64);
  Outputs out;
  out.rgb = rgb;
  Shader shader(context());
  shader.shade(scene, samples.view(), out);
  Light moved = scene.lights()[1];
  moved.position[0] += 1.0f;
  moved.color = {3, 2, 1};
  scene.set_light(1, moved);
  ShadeStats second = shader.shade(scene, samples.view(), out);
  EXPECT_EQ(second.build_seconds, 0.0);
}

TEST(Shader, ChunkedStreamingGivesTheSameBitsAsOneDispatch) {
  std::mt19937 rng(23);
  Scene scene = test::random_scene(rng, {1, 3, 2, SpecularModel::Phong, false, 3});
  SampleBuffer samples = test::random_samples(rng, 20011, 3);
  samples.mask.assign(samples.size(), 1);
  samples.mask[7] = 0;
  const std::size_t n = samples.size();
  for (KernelShape shape : {KernelShape::Vector, KernelShape::Scalar}) {
    for (bool interleaved : {false, true}) {
      std::vector<float> one(3 * n), chunked(3 * n), pos;
      Samples view = samples.view();
      if (interleaved) {
        for (std::size_t i = 0; i < n; ++i)
          pos.insert(pos.end(), {samples.px[i], samples.py[i], samples.pz[i]});
        view.positions = Vec3Input::interleaved(pos, 3);
      }
      Outputs out;
      ShadeOptions o;
      o.shape = shape;
      Shader shader(context());
      out.rgb = one;
      shader.shade(scene, view, out, o);
      // About 1500 samples' worth of buffers per chunk: 14 chunks, the last one partial.
      o.memory_budget_bytes = 64 * 1024;
      out.rgb = chunked;
      shader.shade(scene, view, out, o);
      for (std::size_t k = 0; k < 3 * n; ++k)
        ASSERT_EQ(one[k], chunked[k])
            << "element " << k << (interleaved ? " interleaved" : " planar");
    }
  }
}

// The staging arrays of interleaved inputs are the Context's, kept between calls: a later call
// with other arrays, more samples or fewer must see its own inputs, not what an earlier call
// left there. Each result is compared bit for bit with the same samples given as planar arrays
// (read in place), which shares no staging with the interleaved path.
TEST(Shader, InterleavedCallsInSequenceEachShadeTheirOwnInputs) {
  std::mt19937 rng(31);
  Scene scene = test::random_scene(rng, {1, 3, 2});
  Shader shader(context());
  for (std::size_t n : {5000u, 70u, 3001u, 5000u}) {
    SampleBuffer samples = test::random_samples(rng, n, 0);
    std::vector<float> pos, nrm;
    for (std::size_t i = 0; i < n; ++i) {
      pos.insert(pos.end(), {samples.px[i], samples.py[i], samples.pz[i]});
      nrm.insert(nrm.end(), {samples.nx[i], samples.ny[i], samples.nz[i]});
    }
    Samples view;
    view.positions = Vec3Input::interleaved(pos, 3);
    view.normals = Vec3Input::interleaved(nrm, 3);
    std::vector<float> planar(3 * n), interleaved(3 * n);
    Outputs out;
    out.rgb = planar;
    shader.shade(scene, samples.view(), out);
    out.rgb = interleaved;
    shader.shade(scene, view, out);
    for (std::size_t k = 0; k < 3 * n; ++k)
      ASSERT_EQ(planar[k], interleaved[k]) << n << " samples, element " << k;
  }
}

// Half storage rounds positions and normals to half on the way in and the outputs on the way
// out; the shading itself is the float mode's. So against the double reference on the
// half-rounded inputs, each channel is within the mode's bound plus one rounding to half
// (2^-11 relative).
TEST(Shader, HalfStorageIsTheFloatModeOnHalfRoundedInputsAndOutputs) {
  std::mt19937 rng(24);
  Scene scene = test::random_scene(rng, {1, 3, 2, SpecularModel::Blinn, false, 1});
  SampleBuffer samples = test::random_samples(rng, 4099, 0);
  SampleBuffer rounded = samples;
  for (auto* v : {&rounded.px, &rounded.py, &rounded.pz, &rounded.nx, &rounded.ny, &rounded.nz})
    for (float& f : *v) f = cl_half_to_float(cl_half_from_float(f, CL_HALF_RTE));
  const std::size_t n = samples.size();
  std::vector<double> ref(3 * n);
  shade_reference(scene, rounded.view(), ref.data());
  const std::vector<double> mag = test::term_magnitude(scene, rounded);
  double p = 0;
  for (const auto& m : scene.materials()) p = std::max<double>(p, m.shininess);
  for (const auto& l : scene.lights()) p = std::max<double>(p, l.exponent);
  for (Precision precision : {Precision::Precise, Precision::Fast}) {
    for (KernelShape shape : {KernelShape::Vector, KernelShape::Scalar}) {
      std::vector<float> rgb(3 * n);
      Outputs out;
      out.rgb = rgb;
      ShadeOptions o;
      o.precision = precision;
      o.shape = shape;
      o.half_storage = true;
      Shader(context()).shade(scene, samples.view(), out, o);
      std::size_t failures = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (test::discontinuity_margin(scene, rounded, i) < 1e-5) continue;
        for (int c = 0; c < 3; ++c) {
          const double r = ref[3 * i + c];
          const double mode =
              precision == Precision::Precise
                  ? 64.0 * std::ldexp(1.0, -23) * (1.0 + p) * std::abs(r) + std::ldexp(1.0, -24)
                  : (std::abs(r) <= 1.0 ? 1.0 / 1024.0 : 1e-3 * std::abs(r));
          const double tol = mode + std::ldexp(std::abs(r), -11) + 1e-7 * mag[3 * i + c];
          if (!(std::abs(rgb[3 * i + c] - r) <= tol) && failures++ < 5)
            ADD_FAILURE() << to_string(precision) << " sample " << i << " channel " << c << ": "
                          << rgb[3 * i + c] << " vs " << r << ", tolerance " << tol;
        }
      }
      EXPECT_EQ(failures, 0u);
    }
  }
}

TEST(Shader, HalfStorageSaturatesAtTheLargestHalf) {
  SceneDesc d;
  d.eye = {0, 0, 5};
  Material m;
  m.name = "bright";
  m.emission = {1e6f, 70000.0f, 1.0f};
  d.materials = {m};
  Scene scene(d);
  SampleBuffer s = test::random_samples(*std::make_unique<std::mt19937>(25), 20, 0);
  std::vector<float> rgb(60);
  Outputs out;
  out.rgb = rgb;
  ShadeOptions o;
  o.half_storage = true;
  Shader(context()).shade(scene, s.view(), out, o);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(rgb[3 * i + 0], 65504.0f);
    EXPECT_EQ(rgb[3 * i + 1], 65504.0f);
    EXPECT_EQ(rgb[3 * i + 2], 1.0f);
  }
}

TEST(Shader, HalfStorageWithReferencePrecisionIsRejected) {
  std::mt19937 rng(26);
  Scene scene = test::random_scene(rng, {});
  SampleBuffer s = test::random_samples(rng, 4, 0);
  std::vector<float> rgb(12);
  Outputs out;
  out.rgb = rgb;
  ShadeOptions o;
  o.precision = Precision::Reference;
  o.half_storage = true;
  EXPECT_THROW(Shader(context()).shade(scene, s.view(), out, o), InputError);
}

TEST(Shader, ParsesPrecisionAndShapeNames) {
  EXPECT_EQ(parse_precision("reference"), Precision::Reference);
  EXPECT_EQ(parse_precision("precise"), Precision::Precise);
  EXPECT_EQ(parse_precision("fast"), Precision::Fast);
  EXPECT_THROW(parse_precision("exact"), InputError);
  EXPECT_EQ(parse_kernel_shape("vector"), KernelShape::Vector);
  EXPECT_THROW(parse_kernel_shape("wide"), InputError);
}

}  // namespace
}  // namespace clshade
