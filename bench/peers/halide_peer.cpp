// The Halide peer: the model as a Halide user would write it for the CPU, JIT-compiled once for
// the host. Samples are a Func over the sample index; the schedule splits them into blocks
// spread over Halide's thread pool, and within a block the lights are the outer loop and the
// samples the inner, vectorised one, as in the OpenMP peer.
//
// The lights are a runtime table (one RDom per light type over its slice of the table), not
// unrolled into the pipeline at JIT time: moving, recolouring or adding lights then needs no
// recompilation, a scene with a thousand lights does not become a thousand-term expression that
// takes minutes to compile, and one RDom per type keeps type tests out of the loop bodies. What
// is fixed per pipeline is what changes the code: the specular model and, for the squaring
// variant, the shininess.
#include <Halide.h>

#include <algorithm>
#include <cfloat>
#include <stdexcept>
#include <string>
#include <vector>

#include "peers.hpp"

namespace clshade::bench {
namespace {

using Halide::Expr;
using Halide::Func;
using Halide::TailStrategy;
using Halide::Tuple;
using Halide::Var;

// The light table's rows: one column of kFields floats per light. The material's colours are
// folded into the light's (k_a a_i, k_d c_i, k_s c_i): with one material they are per-light
// constants, and that leaves three accumulators instead of nine.
enum Field {
  kPosX,
  kPosY,
  kPosZ,
  kDirX,
  kDirY,
  kDirZ,
  kAmbR,
  kAmbG,
  kAmbB,
  kDifR,
  kDifG,
  kDifB,
  kSpeR,
  kSpeG,
  kSpeB,
  kAttC,
  kAttL,
  kAttQ,
  kCosCutoff,
  kExponent,
  kFields
};

// x^p for a non-negative integer p, unrolled into squarings and products while the pipeline is
// defined.
Expr power_by_squaring(Expr x, unsigned p) {
  Expr result;
  Expr square = x;
  while (p != 0) {
    if (p & 1u) result = result.defined() ? result * square : square;
    p >>= 1;
    if (p != 0) square = square * square;
  }
  return result.defined() ? result : Expr(1.0f);
}

class HalidePipeline final : public HalidePeer {
 public:
  HalidePipeline(const HostScene& scene, std::size_t samples, Power power);
  void run(const PlanarSamples& in, float* rgb) override;
  std::string target() const override { return target_.to_string(); }

 private:
  Halide::ImageParam px_{Halide::Float(32), 1, "px"}, py_{Halide::Float(32), 1, "py"},
      pz_{Halide::Float(32), 1, "pz"}, nx_{Halide::Float(32), 1, "nx"},
      ny_{Halide::Float(32), 1, "ny"}, nz_{Halide::Float(32), 1, "nz"};
  Halide::ImageParam lights_{Halide::Float(32), 2, "lights"};
  Halide::Param<int> point_count_{"point_count"}, spot_count_{"spot_count"},
      directional_count_{"directional_count"};
  Halide::Param<float> shininess_{"shininess"};
  Halide::Buffer<float> light_table_;
  Halide::Pipeline pipeline_;
  Halide::Target target_;
  float base_[3];  // e_m + k_a c_a
};

HalidePipeline::HalidePipeline(const HostScene& s, std::size_t samples, Power power) {
  if (!applicable(power, s.shininess))
    throw std::invalid_argument("Halide squaring needs an integer shininess");

  // Point lights first, then spot lights with a cone, then directional ones; a spot light
  // without a cone is a point light.
  std::vector<const HostLight*> order;
  int counts[3] = {0, 0, 0};
  for (int kind = 0; kind < 3; ++kind) {
    for (const HostLight& l : s.lights) {
      const int k = l.type == LightType::Directional          ? 2
                    : l.type == LightType::Spot && l.has_cone ? 1
                                                              : 0;
      if (k != kind) continue;
      order.push_back(&l);
      ++counts[kind];
    }
  }
  light_table_ = Halide::Buffer<float>(kFields, std::max<int>(1, static_cast<int>(order.size())));
  light_table_.fill(0.0f);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const HostLight& l = *order[i];
    const int j = static_cast<int>(i);
    for (int c = 0; c < 3; ++c) {
      light_table_(kPosX + c, j) = l.pos[c];
      light_table_(kDirX + c, j) = l.dir[c];
      light_table_(kAmbR + c, j) = s.ka[c] * l.ambient[c];
      light_table_(kDifR + c, j) = s.kd[c] * l.color[c];
      light_table_(kSpeR + c, j) = s.ks[c] * l.color[c];
    }
    light_table_(kAttC, j) = l.att_c;
    light_table_(kAttL, j) = l.att_l;
    light_table_(kAttQ, j) = l.att_q;
    light_table_(kCosCutoff, j) = l.cos_cutoff;
    light_table_(kExponent, j) = l.exponent;
  }
  point_count_.set(counts[0]);
  spot_count_.set(counts[1]);
  directional_count_.set(counts[2]);
  shininess_.set(s.shininess);
  for (int c = 0; c < 3; ++c) base_[c] = s.ke[c] + s.ka[c] * s.global_ambient[c];

  Var x("x"), c("c");
  auto cone_power = [&](Expr base, Expr exponent) {
    return power == Power::FastPow ? Halide::fast_pow(base, exponent) : Halide::pow(base, exponent);
  };
  auto specular_power = [&](Expr v) {
    if (power == Power::Squaring) return power_by_squaring(v, static_cast<unsigned>(s.shininess));
    // fast_pow(0, y) is 0 for every y, also for y = 0.
    if (power == Power::FastPow)
      return Halide::select(shininess_ == 0.0f, 1.0f, Halide::fast_pow(v, shininess_));
    return Halide::pow(v, shininess_);
  };

  // Per sample: the unit normal, the unit vector to the eye and their dot product.
  Func geometry("geometry");
  {
    Expr n_x = nx_(x), n_y = ny_(x), n_z = nz_(x);
    Expr n2 = n_x * n_x + n_y * n_y + n_z * n_z;
    Expr ninv = Halide::select(n2 > 0.0f, 1.0f / Halide::sqrt(n2), 0.0f);
    Expr e_x = s.eye[0] - px_(x), e_y = s.eye[1] - py_(x), e_z = s.eye[2] - pz_(x);
    Expr e2 = e_x * e_x + e_y * e_y + e_z * e_z;
    Expr einv = Halide::select(e2 > 0.0f, 1.0f / Halide::sqrt(e2), 0.0f);
    n_x *= ninv;
    n_y *= ninv;
    n_z *= ninv;
    e_x *= einv;
    e_y *= einv;
    e_z *= einv;
    geometry(x) = Tuple(n_x, n_y, n_z, e_x, e_y, e_z, n_x * e_x + n_y * e_y + n_z * e_z);
  }

  Func sum("sum");
  sum(x) = Tuple(0.0f, 0.0f, 0.0f);
  // One light's term for every channel, for light `i` of the table.
  auto light_term = [&](Expr i, int kind) {
    auto f = [&](int field) { return lights_(field, i); };
    Expr lx, ly, lz, weight;
    if (kind == 2) {
      lx = f(kDirX);
      ly = f(kDirY);
      lz = f(kDirZ);
      weight = 1.0f;
    } else {
      Expr wx = f(kPosX) - px_(x), wy = f(kPosY) - py_(x), wz = f(kPosZ) - pz_(x);
      Expr d2 = wx * wx + wy * wy + wz * wz;
      Expr d = Halide::sqrt(d2);
      Expr inv = Halide::select(d > 0.0f, 1.0f / d, 0.0f);
      lx = wx * inv;
      ly = wy * inv;
      lz = wz * inv;
      weight = 1.0f / Halide::max(f(kAttC) + f(kAttL) * d + f(kAttQ) * d2, FLT_MIN);
      if (kind == 1) {
        Expr cs = Halide::min(-(lx * f(kDirX) + ly * f(kDirY) + lz * f(kDirZ)), 1.0f);
        // Selected, not multiplied: outside the cone cs may be negative and pow NaN.
        weight *= Halide::select(cs > f(kCosCutoff), cone_power(cs, f(kExponent)), 0.0f);
      }
    }
    Expr nrm_x = geometry(x)[0], nrm_y = geometry(x)[1], nrm_z = geometry(x)[2];
    Expr eye_x = geometry(x)[3], eye_y = geometry(x)[4], eye_z = geometry(x)[5];
    Expr n_dot_e = geometry(x)[6];
    Expr n_dot_l = nrm_x * lx + nrm_y * ly + nrm_z * lz;
    Expr lit = Halide::select(n_dot_l > 0.0f, weight, 0.0f);
    Expr v;
    if (s.blinn) {
      Expr hx = lx + eye_x, hy = ly + eye_y, hz = lz + eye_z;
      Expr h2 = hx * hx + hy * hy + hz * hz;
      v = Halide::select(h2 > 0.0f, (nrm_x * hx + nrm_y * hy + nrm_z * hz) / Halide::sqrt(h2),
                         0.0f);
    } else {
      v = 2.0f * n_dot_l * n_dot_e - (lx * eye_x + ly * eye_y + lz * eye_z);
    }
    Expr spec = specular_power(Halide::clamp(v, 0.0f, 1.0f));
    Expr wd = lit * n_dot_l, ws = lit * spec;
    return Tuple(sum(x)[0] + weight * f(kAmbR) + wd * f(kDifR) + ws * f(kSpeR),
                 sum(x)[1] + weight * f(kAmbG) + wd * f(kDifG) + ws * f(kSpeG),
                 sum(x)[2] + weight * f(kAmbB) + wd * f(kDifB) + ws * f(kSpeB));
  };
  Halide::RDom point_lights(0, point_count_, "point_lights");
  Halide::RDom spot_lights(point_count_, spot_count_, "spot_lights");
  Halide::RDom directional_lights(point_count_ + spot_count_, directional_count_,
                                  "directional_lights");
  sum(x) = light_term(point_lights, 0);
  sum(x) = light_term(spot_lights, 1);
  sum(x) = light_term(directional_lights, 2);

  Func out("rgb");
  out(x, c) = Halide::mux(c, {base_[0] + sum(x)[0], base_[1] + sum(x)[1], base_[2] + sum(x)[2]});

  // Interleaved rgb, as the bench's output array holds it.
  out.output_buffer().dim(0).set_stride(3).dim(1).set_min(0).set_extent(3).set_stride(1);
  for (Halide::ImageParam* p : {&px_, &py_, &pz_, &nx_, &ny_, &nz_})
    p->dim(0).set_min(0).set_stride(1);

  target_ = Halide::get_host_target();
  // Beyond 2 GiB the buffers need 64-bit addressing, which costs on every access otherwise.
  if (samples * 3 * sizeof(float) > 0x7fffffffu) target_.set_feature(Halide::Target::LargeBuffers);
  const int vec = 2 * target_.natural_vector_size<float>();
  const int block = 512;
  Var xo("xo"), xi("xi");
  // Blocks to the thread pool; within one, samples in vectors, channels unrolled so the three
  // strided stores become one interleaving store. Tails are guarded: any sample count works.
  out.bound(c, 0, 3)
      .reorder(c, x)
      .split(x, xo, xi, block, TailStrategy::GuardWithIf)
      .vectorize(xi, vec, TailStrategy::GuardWithIf)
      .unroll(c)
      .parallel(xo);
  geometry.compute_at(out, xo).vectorize(x, vec, TailStrategy::GuardWithIf);
  sum.compute_at(out, xo).vectorize(x, vec, TailStrategy::GuardWithIf);
  // Lights outside, samples inside: each light's constants are loaded once per block.
  sum.update(0).reorder(x, point_lights).vectorize(x, vec, TailStrategy::GuardWithIf);
  sum.update(1).reorder(x, spot_lights).vectorize(x, vec, TailStrategy::GuardWithIf);
  sum.update(2).reorder(x, directional_lights).vectorize(x, vec, TailStrategy::GuardWithIf);

  pipeline_ = Halide::Pipeline(out);
  pipeline_.compile_jit(target_);
  lights_.set(light_table_);
}

void HalidePipeline::run(const PlanarSamples& in, float* rgb) {
  const int n = static_cast<int>(in.count);
  // The bench's arrays, wrapped without copies; Halide does not write its inputs.
  auto wrap = [n](const float* p) { return Halide::Buffer<float>(const_cast<float*>(p), n); };
  px_.set(wrap(in.px));
  py_.set(wrap(in.py));
  pz_.set(wrap(in.pz));
  nx_.set(wrap(in.nx));
  ny_.set(wrap(in.ny));
  nz_.set(wrap(in.nz));
  const halide_dimension_t shape[2] = {{0, n, 3}, {0, 3, 1}};
  Halide::Buffer<float> out(rgb, 2, shape);
  pipeline_.realize(out, target_);
}

}  // namespace
}  // namespace clshade::bench

// The module's one entry point (halide_loader.cpp looks it up). Errors come back as text: the
// caller need not know Halide's exception types.
extern "C" clshade::bench::HalidePeer* clshade_bench_make_halide_peer(
    const clshade::bench::HostScene* scene, std::size_t samples, int power, std::string* error) {
  try {
    return new clshade::bench::HalidePipeline(
        *scene, samples, static_cast<clshade::bench::HalidePeer::Power>(power));
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown exception";
  }
  return nullptr;
}
