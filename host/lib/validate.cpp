#include "validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

#include "clshade/errors.hpp"
#include "parallel.hpp"

namespace clshade {

namespace {

// Samples per block of the scan: small enough that a block's flags stay in L1, large enough
// that the per-block bookkeeping costs nothing.
constexpr std::size_t kBlock = 4096;

bool finite_bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, 4);
  return (b & 0x7f800000u) != 0x7f800000u;
}

// One slice's findings.
struct SliceScan {
  std::size_t nonfinite = 0;
  std::size_t first_nonfinite = std::numeric_limits<std::size_t>::max();
  std::size_t first_bad_material = std::numeric_limits<std::size_t>::max();
  bool any = false;
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
};

// Non-finite flags of samples [b, e) of a planar input, 1 where some coordinate is NaN or
// infinite: a branch-free loop over the three arrays that the compiler vectorises.
void planar_bad(const Vec3Input& v, std::size_t b, std::size_t e, std::uint8_t* bad) {
  for (std::size_t i = b; i < e; ++i) {
    std::uint32_t x, y, z;
    std::memcpy(&x, v.x + i, 4);
    std::memcpy(&y, v.y + i, 4);
    std::memcpy(&z, v.z + i, 4);
    const std::uint32_t m = 0x7f800000u;
    bad[i - b] |= static_cast<std::uint8_t>(((x & m) == m) | ((y & m) == m) | ((z & m) == m));
  }
}

void any_bad(const Vec3Input& v, std::size_t b, std::size_t e, std::uint8_t* bad) {
  if (v.is_planar()) return planar_bad(v, b, e, bad);
  for (std::size_t i = b; i < e; ++i) {
    float p[3];
    v.get(i, p);
    bad[i - b] |=
        static_cast<std::uint8_t>(!finite_bits(p[0]) || !finite_bits(p[1]) || !finite_bits(p[2]));
  }
}

// True when some shaded sample of [b, e) has a NaN or infinite coordinate, for planar inputs:
// one branch-free pass over the six arrays (and the mask) that the compiler vectorises, so that
// the scan runs at memory speed.
bool planar_block_has_nonfinite(const Samples& s, std::size_t b, std::size_t e) {
  const auto* __restrict px = reinterpret_cast<const std::uint32_t*>(s.positions.x);
  const auto* __restrict py = reinterpret_cast<const std::uint32_t*>(s.positions.y);
  const auto* __restrict pz = reinterpret_cast<const std::uint32_t*>(s.positions.z);
  const auto* __restrict nx = reinterpret_cast<const std::uint32_t*>(s.normals.x);
  const auto* __restrict ny = reinterpret_cast<const std::uint32_t*>(s.normals.y);
  const auto* __restrict nz = reinterpret_cast<const std::uint32_t*>(s.normals.z);
  const std::uint8_t* __restrict mask = s.mask;
  const std::uint32_t m = 0x7f800000u;
  std::uint32_t acc = 0;
  if (!mask) {
    for (std::size_t i = b; i < e; ++i)
      acc |= ((px[i] & m) == m) | ((py[i] & m) == m) | ((pz[i] & m) == m) | ((nx[i] & m) == m) |
             ((ny[i] & m) == m) | ((nz[i] & m) == m);
  } else {
    for (std::size_t i = b; i < e; ++i)
      acc |= (((px[i] & m) == m) | ((py[i] & m) == m) | ((pz[i] & m) == m) | ((nx[i] & m) == m) |
              ((ny[i] & m) == m) | ((nz[i] & m) == m)) &
             (mask[i] != 0);
  }
  return acc != 0;
}

// The same for one input in any layout: interleaved xyz floats `stride` apart are read in place
// (a flat pass over the words when they are packed, stride 12, and nothing is masked); an input
// whose floats are not 4-byte aligned is reported as flagged, to be looked at sample by sample.
bool vec3_block_has_nonfinite(const Vec3Input& v, const std::uint8_t* mask, std::size_t b,
                              std::size_t e) {
  const std::uint32_t m = 0x7f800000u;
  const auto address = reinterpret_cast<std::uintptr_t>(v.interleaved_data);
  if (v.stride_bytes % 4 != 0 || address % 4 != 0) return true;
  const auto* __restrict w = reinterpret_cast<const std::uint32_t*>(v.interleaved_data);
  const std::size_t step = v.stride_bytes / 4;
  std::uint32_t acc = 0;
  if (step == 3 && !mask) {
    for (std::size_t i = 3 * b; i < 3 * e; ++i) acc |= (w[i] & m) == m;
  } else {
    for (std::size_t i = b; i < e; ++i) {
      const std::uint32_t* p = w + i * step;
      acc |= (((p[0] & m) == m) | ((p[1] & m) == m) | ((p[2] & m) == m)) & (!mask || mask[i] != 0);
    }
  }
  return acc != 0;
}

bool block_has_nonfinite(const Samples& s, std::size_t b, std::size_t e) {
  if (s.positions.is_planar() && s.normals.is_planar()) return planar_block_has_nonfinite(s, b, e);
  // Mixed layouts: the planar one through the same strided loop, one array at a time.
  auto one = [&](const Vec3Input& v) {
    if (!v.is_planar()) return vec3_block_has_nonfinite(v, s.mask, b, e);
    std::uint8_t bad[kBlock] = {};
    bool any = false;
    for (std::size_t c = b; c < e; c += kBlock) {
      const std::size_t ce = std::min(e, c + kBlock);
      std::fill(bad, bad + (ce - c), std::uint8_t{0});
      planar_bad(v, c, ce, bad);
      for (std::size_t i = c; i < ce; ++i) any |= bad[i - c] && (!s.mask || s.mask[i] != 0);
    }
    return any;
  };
  return one(s.positions) || one(s.normals);
}

SliceScan scan_slice(const Samples& s, std::size_t b0, std::size_t b1, std::size_t materials,
                     bool want_box) {
  SliceScan r;
  // Finite, and nothing else to learn: the usual call is one pass at memory speed.
  if (!s.has_materials() && !want_box && !block_has_nonfinite(s, b0, b1)) return r;
  std::uint8_t bad[kBlock];
  for (std::size_t b = b0; b < b1; b += kBlock) {
    const std::size_t e = std::min(b1, b + kBlock);
    // The common case, every sample finite, costs one vectorised pass; a block with a
    // non-finite sample (or unaligned interleaved input) is looked at sample by sample.
    const bool flagged = block_has_nonfinite(s, b, e);
    if (flagged) {
      std::fill(bad, bad + (e - b), std::uint8_t{0});
      any_bad(s.positions, b, e, bad);
      any_bad(s.normals, b, e, bad);
      for (std::size_t i = b; i < e; ++i) {
        if (s.mask && s.mask[i] == 0) bad[i - b] = 0;
        if (bad[i - b] && r.nonfinite++ == 0) r.first_nonfinite = i;
      }
    }
    auto shaded = [&](std::size_t i) {
      return !(flagged && bad[i - b]) && !(s.mask && s.mask[i] == 0);
    };
    // Material indices of shaded, finite samples (a rejected or zeroed sample's index does
    // not matter).
    if (s.has_materials() && r.first_bad_material == std::numeric_limits<std::size_t>::max()) {
      std::uint32_t top = 0;
      if (!flagged && !s.mask) {
        if (s.material_u32)
          for (std::size_t i = b; i < e; ++i) top = std::max(top, s.material_u32[i]);
        else
          for (std::size_t i = b; i < e; ++i) top = std::max<std::uint32_t>(top, s.material_u16[i]);
      } else {
        for (std::size_t i = b; i < e; ++i)
          if (shaded(i)) top = std::max(top, s.material(i));
      }
      if (top >= materials) {
        for (std::size_t i = b; i < e; ++i) {
          if (shaded(i) && s.material(i) >= materials) {
            r.first_bad_material = i;
            break;
          }
        }
      }
    }
    if (want_box) {
      for (std::size_t i = b; i < e; ++i) {
        if (!shaded(i)) continue;
        float p[3];
        s.positions.get(i, p);
        for (int k = 0; k < 3; ++k) {
          r.lo[k] = r.any ? std::min(r.lo[k], p[k]) : p[k];
          r.hi[k] = r.any ? std::max(r.hi[k], p[k]) : p[k];
        }
        r.any = true;
      }
    }
  }
  return r;
}

[[noreturn]] void mismatch(std::size_t n, const char* what, std::size_t m) {
  throw InputError(std::string("sample arrays have mismatched lengths: positions ") +
                   std::to_string(n) + ", " + what + " " + std::to_string(m));
}

std::string describe_nonfinite(const Samples& s, std::size_t i) {
  float p[3], nn[3];
  s.positions.get(i, p);
  s.normals.get(i, nn);
  const bool position_ok = finite_bits(p[0]) && finite_bits(p[1]) && finite_bits(p[2]);
  const float* v = position_ok ? nn : p;
  std::ostringstream os;
  os << (position_ok ? "normal" : "position") << " (" << v[0] << ", " << v[1] << ", " << v[2]
     << ")";
  return os.str();
}

template <typename T>
void check_length(const Span<T>& a, const char* name, std::size_t per_sample, std::size_t n,
                  const char* unit) {
  if (!a || a.size >= per_sample * n) return;
  throw InputError(std::string("Outputs::") + name + " holds " + std::to_string(a.size) + " " +
                   unit + "; this call needs " + std::to_string(per_sample * n) + " (" +
                   std::to_string(per_sample) + " per sample for " + std::to_string(n) +
                   " samples)");
}

template <typename E>
void check_enum(E value, E last, const char* name) {
  const auto v = static_cast<int>(value);
  if (v < 0 || v > static_cast<int>(last))
    throw InputError(std::string("ShadeOptions::") + name + " holds " + std::to_string(v) +
                     ", which is none of its enumerators");
}

}  // namespace

void check_vec3_input(const Vec3Input& v, const char* name) {
  if (v.count == 0) return;
  const std::string n = std::to_string(v.count);
  if (v.is_planar()) {
    const char* missing = !v.x ? "x" : !v.y ? "y" : !v.z ? "z" : nullptr;
    if (missing)
      throw InputError(std::string(name) + ": the " + missing + " array is null for " + n +
                       " samples; give three planar arrays (Vec3Input::planar) or one "
                       "interleaved array (Vec3Input::interleaved)");
  } else if (v.stride_bytes < 3 * sizeof(float)) {
    throw InputError(std::string(name) + ": an interleaved stride of " +
                     std::to_string(v.stride_bytes) +
                     " bytes is smaller than 3 floats; give the distance between consecutive "
                     "elements in bytes (12 for xyz, 16 for xyzw)");
  }
}

void check_outputs(const Outputs& out, std::size_t n) {
  if (n == 0) return;
  if (!out.rgb && !out.rgb_double) throw InputError("no output array (Outputs::rgb is empty)");
  check_length(out.rgb, "rgb", 3, n, "floats");
  check_length(out.ambient, "ambient", 3, n, "floats");
  check_length(out.diffuse, "diffuse", 3, n, "floats");
  check_length(out.specular, "specular", 3, n, "floats");
  check_length(out.lights, "lights", 1, n, "counts");
  check_length(out.rgb_double, "rgb_double", 3, n, "doubles");
}

unsigned cull_tile_size(const ShadeOptions& options) {
  return options.cull_tile_size ? options.cull_tile_size : 256u;
}

void check_options(const ShadeOptions& options, const Outputs& out, std::size_t n) {
  check_enum(options.precision, Precision::Fast, "precision");
  check_enum(options.shape, KernelShape::Scalar, "shape");
  check_enum(options.specialise, Specialise::Always, "specialise");
  check_enum(options.nonfinite, NonFinitePolicy::ShadeAsZero, "nonfinite");
  check_enum(options.origin_mode, OriginMode::Auto, "origin_mode");
  if (options.origin_mode == OriginMode::Given) {
    const auto& o = options.origin;
    if (!std::isfinite(o[0]) || !std::isfinite(o[1]) || !std::isfinite(o[2])) {
      std::ostringstream os;
      os << "ShadeOptions::origin (" << o[0] << ", " << o[1] << ", " << o[2]
         << ") is not finite; OriginMode::Given needs the finite world point the positions are "
            "relative to";
      throw InputError(os.str());
    }
  }
  if (out.rgb_double && options.precision != Precision::Reference)
    throw InputError("Outputs::rgb_double needs precision 'reference'");
  const double t = options.cull_threshold;
  if (!std::isfinite(t))
    throw InputError("cull threshold " + std::to_string(t) +
                     " is not a finite number (a negative one turns culling off)");
  if (t < 0) return;
  const unsigned size = cull_tile_size(options);
  if (size < 16 || size > 4096 || (size & (size - 1)) != 0)
    throw InputError("cull tile size " + std::to_string(size) +
                     " is not a power of two in [16, 4096]");
  if (options.image_width > 0 && n % options.image_width != 0)
    throw InputError("image width " + std::to_string(options.image_width) +
                     " does not divide the " + std::to_string(n) + " samples");
}

SampleScan validate_samples(const Scene& scene, const Samples& s, const Outputs* out,
                            const ShadeOptions& options, bool want_box) {
  SampleScan scan;
  const std::size_t n = s.positions.count;
  if (s.normals.count != n) mismatch(n, "normals", s.normals.count);
  if (n == 0) return scan;
  check_vec3_input(s.positions, "positions");
  check_vec3_input(s.normals, "normals");
  if (s.material_u16 && s.material_u32)
    throw InputError("give either 16-bit or 32-bit material indices, not both");
  if (s.has_materials() && s.material_count != n) mismatch(n, "material indices", s.material_count);
  if (s.mask && s.mask_count != n) mismatch(n, "mask", s.mask_count);
  if (out) check_outputs(*out, n);

  const std::size_t materials = scene.materials().size();
  const std::size_t slices = std::max<std::size_t>(1, (n + kBlock - 1) / kBlock);
  std::vector<SliceScan> parts(std::min<std::size_t>(slices, 64));
  const std::size_t per = (slices + parts.size() - 1) / parts.size() * kBlock;
  parallel_for(parts.size(), [&](std::size_t p0, std::size_t p1) {
    for (std::size_t p = p0; p < p1; ++p) {
      const std::size_t b = std::min(n, p * per), e = std::min(n, b + per);
      parts[p] = scan_slice(s, b, e, materials, want_box);
    }
  });
  std::size_t first_nonfinite = std::numeric_limits<std::size_t>::max();
  std::size_t first_bad_material = std::numeric_limits<std::size_t>::max();
  for (const SliceScan& r : parts) {
    scan.nonfinite += r.nonfinite;
    first_nonfinite = std::min(first_nonfinite, r.first_nonfinite);
    first_bad_material = std::min(first_bad_material, r.first_bad_material);
    if (r.any) {
      for (int k = 0; k < 3; ++k) {
        scan.lo[k] = scan.any ? std::min<double>(scan.lo[k], r.lo[k]) : r.lo[k];
        scan.hi[k] = scan.any ? std::max<double>(scan.hi[k], r.hi[k]) : r.hi[k];
      }
      scan.any = true;
    }
  }
  const bool zero_bad = options.nonfinite == NonFinitePolicy::ShadeAsZero;
  if (scan.nonfinite && !zero_bad) {
    throw InputError(std::to_string(scan.nonfinite) +
                     " samples have non-finite positions or normals; the first is sample " +
                     std::to_string(first_nonfinite) + " with " +
                     describe_nonfinite(s, first_nonfinite) +
                     "; fix or mask them, or shade them as 0 with NonFinitePolicy::ShadeAsZero");
  }
  if (first_bad_material != std::numeric_limits<std::size_t>::max()) {
    throw InputError("sample " + std::to_string(first_bad_material) + ": material index " +
                     std::to_string(s.material(first_bad_material)) + " is beyond the scene's " +
                     std::to_string(materials) + " materials");
  }
  if (scan.nonfinite) {
    // Rare: build the combined mask in a second pass.
    scan.mask.assign(n, 1);
    if (s.mask) std::copy(s.mask, s.mask + n, scan.mask.begin());
    parallel_for(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        float p[3], nn[3];
        s.positions.get(i, p);
        s.normals.get(i, nn);
        if (!finite_bits(p[0]) || !finite_bits(p[1]) || !finite_bits(p[2]) || !finite_bits(nn[0]) ||
            !finite_bits(nn[1]) || !finite_bits(nn[2]))
          scan.mask[i] = 0;
      }
    });
  }
  return scan;
}

}  // namespace clshade
