#include "cull.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>

#include "parallel.hpp"

namespace clshade {

namespace {

// ---------------------------------------------------------------------------------------------
// Bounds

// Safety margins for the float kernels: a cosine evaluated in float is within about 1e-6 of the
// exact one for unit vectors, so a cone or a normal hemisphere counts as missed only with this
// much to spare (docs/CULLING.md).
constexpr double kCosMargin = 1e-5;
// The bounds are computed in double; this covers their own rounding.
constexpr double kBoundScale = 1.0 + 1e-9;

// A cone of directions: unit axis and the cosine and sine of its half-angle (in [0, pi]).
struct Cone {
  double axis[3];
  double cos_half, sin_half;
};

double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The largest cos(angle) between any direction of cone `a` and any of cone `b`: the cosine of
// max(0, angle between the axes - both half-angles).
double max_cos_between(const Cone& a, const Cone& b) {
  // Half-angles add: cos and sin of (alpha + beta).
  const double c = a.cos_half * b.cos_half - a.sin_half * b.sin_half;
  const double s = a.sin_half * b.cos_half + a.cos_half * b.sin_half;
  if (s < 0.0) return 1.0;  // together wider than pi: they overlap
  const double ct = std::max(-1.0, std::min(1.0, dot3(a.axis, b.axis)));
  if (ct >= c) return 1.0;  // the axes are closer than the half-angles
  const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
  return ct * c + st * s;  // cos(theta - (alpha + beta))
}

// What the bound of a light needs from the scene's materials, per colour channel: the largest
// ambient, diffuse and specular factors.
struct MaterialMax {
  double ka[3] = {0, 0, 0}, kd[3] = {0, 0, 0}, ks[3] = {0, 0, 0};
};

MaterialMax material_max(const Scene& scene) {
  MaterialMax m;
  for (const Material& mat : scene.materials()) {
    for (int c = 0; c < 3; ++c) {
      m.ka[c] = std::max(m.ka[c], static_cast<double>(mat.ambient[c]));
      m.kd[c] = std::max(m.kd[c], static_cast<double>(mat.diffuse[c]));
      m.ks[c] = std::max(m.ks[c], static_cast<double>(mat.specular[c]));
    }
  }
  return m;
}

// A light, prepared for bounding.
struct BoundLight {
  bool directional, has_cone;
  double pos[3];
  double dir[3];  // directional: towards the light; spot: the cone axis
  double cos_cutoff, exponent;
  double kc, kl, kq;
  double range;                   // 0: none
  double amb[3], dif[3], spe[3];  // light colour times the material maxima
};

BoundLight prepare(const Light& l, const DerivedLight& d, const MaterialMax& m) {
  BoundLight b{};
  b.directional = d.directional;
  b.has_cone = d.cone;
  for (int k = 0; k < 3; ++k) {
    b.pos[k] = l.position[k];
    b.dir[k] = d.direction[k];
    b.amb[k] = static_cast<double>(l.ambient[k]) * m.ka[k];
    b.dif[k] = static_cast<double>(l.color[k]) * m.kd[k];
    b.spe[k] = static_cast<double>(l.color[k]) * m.ks[k];
  }
  b.cos_cutoff = d.cone ? d.cos_cutoff : cos_degrees(l.cutoff);
  b.exponent = l.exponent;
  b.kc = l.attenuation[0];
  b.kl = l.attenuation[1];
  b.kq = l.attenuation[2];
  b.range = d.ranged ? static_cast<double>(l.range) : 0.0;
  return b;
}

// The normals of a box of samples: a unit axis and the cosine and sine of the half-angle of a
// cone around it that holds them all (valid false: none was found).
struct NormalCone {
  bool valid = false;
  double axis[3] = {0, 0, 1};
  double cos_half = -1.0, sin_half = 0.0;
};

// A box of samples, prepared for bounding.
struct Box {
  double lo[3], hi[3];
  double centre[3], radius;  // bounding sphere
  bool lit;                  // some sample has a non-zero normal
  NormalCone normals;
};

Box make_box(const double lo[3], const double hi[3], bool lit, const NormalCone& cone) {
  Box b;
  double r2 = 0;
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = lo[k];
    b.hi[k] = hi[k];
    b.centre[k] = 0.5 * (lo[k] + hi[k]);
    const double h = 0.5 * (hi[k] - lo[k]);
    r2 += h * h;
  }
  b.radius = std::sqrt(r2);
  b.lit = lit;
  b.normals = cone;
  return b;
}

double box_distance2(const Box& b, const double p[3]) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::max({b.lo[k] - p[k], 0.0, p[k] - b.hi[k]});
    d2 += e * e;
  }
  return d2;
}

double box_distance(const Box& b, const double p[3]) { return std::sqrt(box_distance2(b, p)); }

// True when the light's range misses the box: its contribution is exactly zero there. (Squares
// in double: the comparison is exact up to one rounding of each, far below float positions.)
bool out_of_range(const BoundLight& l, const Box& b) {
  return l.range > 0.0 && box_distance2(b, l.pos) >= l.range * l.range;
}

// Upper bound of the light's contribution to any channel of any sample in the box.
double bound(const BoundLight& l, const Box& b, bool use_normal_cone) {
  double weight = 1.0;          // attenuation x window x spot
  Cone to_light{};              // directions from the box's samples to the light
  bool all_directions = false;  // the light is inside the box's bounding sphere
  if (l.directional) {
    for (int k = 0; k < 3; ++k) to_light.axis[k] = l.dir[k];
    to_light.cos_half = 1.0;
    to_light.sin_half = 0.0;
  } else {
    const double d = box_distance(b, l.pos);
    if (l.range > 0.0 && d >= l.range) return 0.0;
    const double denom = l.kc + l.kl * d + l.kq * d * d;
    weight = 1.0 / std::max(denom, static_cast<double>(FLT_MIN));
    if (l.range > 0.0) {
      const double t = (d / l.range) * (d / l.range);
      const double w = std::max(0.0, 1.0 - t * t);
      weight *= w * w;
    }
    double v[3];
    for (int k = 0; k < 3; ++k) v[k] = l.pos[k] - b.centre[k];
    const double dist = std::sqrt(dot3(v, v));
    if (dist <= b.radius * (1.0 + 1e-12) || dist == 0.0) {
      all_directions = true;
    } else {
      for (int k = 0; k < 3; ++k) to_light.axis[k] = v[k] / dist;
      to_light.sin_half = b.radius / dist;
      to_light.cos_half = std::sqrt(std::max(0.0, 1.0 - to_light.sin_half * to_light.sin_half));
    }
    if (l.has_cone) {
      // The cone's axis against the rays from the light to the box: the reversed to_light.
      double cs = 1.0;
      if (!all_directions) {
        Cone axis{{l.dir[0], l.dir[1], l.dir[2]}, 1.0, 0.0};
        Cone rays = to_light;
        for (double& a : rays.axis) a = -a;
        cs = max_cos_between(axis, rays);
      }
      cs = std::min(1.0, cs + kCosMargin);
      if (cs <= l.cos_cutoff) return 0.0;  // the cone misses every sample
      if (l.exponent > 0.0) weight *= std::pow(cs, l.exponent);
    }
  }
  // Largest n.L over the box's normals.
  double nl = b.lit ? 1.0 : 0.0;
  if (b.lit && use_normal_cone && b.normals.valid && !all_directions) {
    const Cone normals{{b.normals.axis[0], b.normals.axis[1], b.normals.axis[2]},
                       b.normals.cos_half,
                       b.normals.sin_half};
    nl = std::min(1.0, max_cos_between(normals, to_light) + kCosMargin);
    if (nl <= 0.0) nl = 0.0;
  }
  const double spec = nl > 0.0 ? 1.0 : 0.0;  // S <= 1 where n.L > 0, else the term is off
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) worst = std::max(worst, l.amb[c] + nl * l.dif[c] + spec * l.spe[c]);
  return weight * worst * kBoundScale;
}

// ---------------------------------------------------------------------------------------------
// Tiles

struct TileInfo {
  std::size_t first, count;
  Box box;
};

// Bounding box, and with `cone` the normal cone, of samples [first, first + count).
TileInfo tile_info(const TiledSamples& s, std::size_t first, std::size_t count, bool cone_wanted) {
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    float l = s.p[k][first], h = l;
    const float* p = s.p[k];
    for (std::size_t i = first; i < first + count; ++i) {
      l = std::min(l, p[i]);
      h = std::max(h, p[i]);
    }
    lo[k] = l;
    hi[k] = h;
  }
  NormalCone cone;
  std::size_t lit = 0;
  double axis[3] = {0, 0, 0};
  for (std::size_t i = first; i < first + count; ++i) {
    const double n[3] = {s.n[0][i], s.n[1][i], s.n[2][i]};
    const double len2 = dot3(n, n);
    if (len2 == 0.0) continue;
    ++lit;
    if (!cone_wanted) break;
    const double inv = 1.0 / std::sqrt(len2);
    for (int k = 0; k < 3; ++k) axis[k] += n[k] * inv;
  }
  const double alen = std::sqrt(dot3(axis, axis));
  if (cone_wanted && lit > 0 && alen > 1e-3 * static_cast<double>(lit)) {
    for (double& a : axis) a /= alen;
    double worst = 1.0;
    for (std::size_t i = first; i < first + count; ++i) {
      const double n[3] = {s.n[0][i], s.n[1][i], s.n[2][i]};
      const double len2 = dot3(n, n);
      if (len2 > 0.0) worst = std::min(worst, dot3(n, axis) / std::sqrt(len2));
    }
    worst = std::max(-1.0, worst - kCosMargin);
    cone.valid = worst > -1.0;
    for (int k = 0; k < 3; ++k) cone.axis[k] = axis[k];
    cone.cos_half = worst;
    cone.sin_half = std::sqrt(std::max(0.0, 1.0 - worst * worst));
  }
  TileInfo t;
  t.first = first;
  t.count = count;
  t.box = make_box(lo, hi, lit > 0, cone);
  return t;
}

// The box around tiles [t0, t1) (no normal cone).
Box union_box(const std::vector<TileInfo>& tiles, std::size_t t0, std::size_t t1) {
  double lo[3], hi[3];
  bool lit = false;
  for (int k = 0; k < 3; ++k) {
    lo[k] = tiles[t0].box.lo[k];
    hi[k] = tiles[t0].box.hi[k];
  }
  for (std::size_t t = t0; t < t1; ++t) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], tiles[t].box.lo[k]);
      hi[k] = std::max(hi[k], tiles[t].box.hi[k]);
    }
    lit = lit || tiles[t].box.lit;
  }
  return make_box(lo, hi, lit, NormalCone{});
}

// One tile's choice: the packed indices it keeps (ascending) and the summed bound it dropped.
struct Choice {
  std::vector<std::uint32_t> kept;
  double dropped = 0.0;
  bool all = false;  // keeps every light: uses the shared identity list
};

// Greedy within the budget: lights with the smallest bounds go first. Bounds are binned by
// their binary exponent relative to the budget; whole bins are dropped while they fit, then
// lights of the first bin that does not fit, one at a time.
void choose(const std::vector<std::uint32_t>& candidates, const std::vector<double>& bounds,
            double budget, Choice& out) {
  constexpr int kBins = 64;
  std::array<double, kBins + 1> bin_sum{};
  auto bin_of = [&](double b) {
    if (b > budget) return kBins;  // never fits
    int e;
    std::frexp(b / budget, &e);  // b / budget in [2^(e-1), 2^e), e <= 1
    return std::max(0, std::min(kBins - 1, e + kBins - 2));
  };
  for (double b : bounds) bin_sum[bin_of(b)] += b;
  double used = 0.0;
  int full = 0;  // bins [0, full) are dropped whole
  while (full < kBins && used + bin_sum[full] <= budget) used += bin_sum[full++];
  out.kept.clear();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double b = bounds[i];
    const int bin = bin_of(b);
    if (bin < full) continue;
    if (bin == full && full < kBins && used + b <= budget) {
      used += b;
      continue;
    }
    out.kept.push_back(candidates[i]);
  }
  out.dropped = used;
}

// Tile's choice among the candidates of its block: with a threshold, the lights whose bound is
// zero over the tile (cone or normals missed) drop for free and the rest by `choose`; without,
// the lights whose range misses the tile. A list that keeps nearly every light is not worth its
// memory: the tile then keeps all. `nonzero` and `bounds` are scratch.
void choose_for_tile(const std::vector<std::uint32_t>& candidates,
                     const std::vector<BoundLight>& lights, const Box& box, double threshold,
                     bool normal_cone, Choice& c, std::vector<std::uint32_t>& nonzero,
                     std::vector<double>& bounds) {
  const std::size_t light_count = lights.size();
  if (threshold > 0.0) {
    nonzero.clear();
    bounds.clear();
    for (std::uint32_t li : candidates) {
      const double b = bound(lights[li], box, normal_cone);
      if (b > 0.0) {
        nonzero.push_back(li);
        bounds.push_back(b);
      }
    }
    choose(nonzero, bounds, threshold, c);
  } else {
    c.kept.clear();
    for (std::uint32_t li : candidates)
      if (!out_of_range(lights[li], box)) c.kept.push_back(li);
  }
  if (c.kept.size() + light_count / 16 >= light_count) {
    c.all = true;
    c.dropped = 0.0;
    c.kept.clear();
    c.kept.shrink_to_fit();
  }
}

// The kernel's layout: the identity list of every light first, then each tile's own list, its
// group boundaries in `starts`; and the figures of the lists.
void lay_out(const std::vector<Choice>& choices, const std::vector<std::size_t>& group_starts,
             const TiledSamples& samples, unsigned tile_size, TileLists& out) {
  const std::size_t light_count = group_starts.back(), groups = group_starts.size() - 1;
  const std::size_t tiles = choices.size();
  out.lights.resize(light_count);
  for (std::size_t i = 0; i < light_count; ++i) out.lights[i] = static_cast<std::uint32_t>(i);
  out.starts.resize(tiles * (groups + 1));
  out.counts.resize(tiles);
  double evaluated = 0.0;
  for (std::size_t t = 0; t < tiles; ++t) {
    const Choice& c = choices[t];
    std::uint32_t* row = out.starts.data() + t * (groups + 1);
    if (c.all) {
      for (std::size_t g = 0; g <= groups; ++g)
        row[g] = static_cast<std::uint32_t>(group_starts[g]);
      out.counts[t] = static_cast<std::uint32_t>(light_count);
    } else {
      const std::size_t base = out.lights.size();
      out.lights.insert(out.lights.end(), c.kept.begin(), c.kept.end());
      std::size_t k = 0;
      for (std::size_t g = 0; g <= groups; ++g) {
        while (k < c.kept.size() && c.kept[k] < group_starts[g]) ++k;
        row[g] = static_cast<std::uint32_t>(base + k);
      }
      row[groups] = static_cast<std::uint32_t>(base + c.kept.size());
      out.counts[t] = static_cast<std::uint32_t>(c.kept.size());
    }
    out.max_dropped_bound = std::max(out.max_dropped_bound, c.dropped);
    const std::size_t f = t * tile_size;
    evaluated += static_cast<double>(out.counts[t]) *
                 static_cast<double>(std::min(samples.count, f + tile_size) - f);
  }
  out.mean_lights = samples.count ? evaluated / static_cast<double>(samples.count) : 0.0;
}

}  // namespace

TileLists build_tile_lists(const Scene& scene, const LightModel& model, const TiledSamples& samples,
                           unsigned tile_size, double threshold, bool normal_cone) {
  TileLists out;
  const std::size_t light_count = model.lights.size();
  const MaterialMax mat = material_max(scene);
  std::vector<BoundLight> lights;
  lights.reserve(light_count);
  for (const DerivedLight& d : model.lights)
    lights.push_back(prepare(scene.lights()[d.scene_index], d, mat));

  const std::size_t tiles = (samples.count + tile_size - 1) / tile_size;
  out.tiles = tiles;
  std::vector<TileInfo> info(tiles);
  const bool cones = threshold > 0.0 && normal_cone;
  parallel_for(tiles, [&](std::size_t t0, std::size_t t1) {
    for (std::size_t t = t0; t < t1; ++t) {
      const std::size_t f = t * tile_size;
      info[t] = tile_info(samples, f, std::min(samples.count, f + tile_size) - f, cones);
    }
  });
  // Tiles are visited in blocks of consecutive tiles (spatially close, by the tile order); a
  // light that is exactly zero over a block's box is not looked at again for its tiles.
  constexpr std::size_t kBlock = 16;
  const std::size_t blocks = (tiles + kBlock - 1) / kBlock;
  std::vector<Choice> choices(tiles);
  parallel_for(blocks, [&](std::size_t block_begin, std::size_t block_end) {
    std::vector<std::uint32_t> candidates, nonzero;
    std::vector<double> bounds;
    for (std::size_t blk = block_begin; blk < block_end; ++blk) {
      const std::size_t t0 = blk * kBlock, t1 = std::min(tiles, t0 + kBlock);
      const Box block = union_box(info, t0, t1);
      candidates.clear();
      for (std::size_t li = 0; li < light_count; ++li) {
        const bool zero = threshold > 0.0 ? bound(lights[li], block, false) == 0.0
                                          : out_of_range(lights[li], block);
        if (!zero) candidates.push_back(static_cast<std::uint32_t>(li));
      }
      for (std::size_t t = t0; t < t1; ++t)
        choose_for_tile(candidates, lights, info[t].box, threshold, normal_cone, choices[t],
                        nonzero, bounds);
    }
  });

  lay_out(choices, model.group_starts(), samples, tile_size, out);
  return out;
}

}  // namespace clshade
