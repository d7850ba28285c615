#include "stage.hpp"

#include <algorithm>
#include <cstdint>

#include "clshade/errors.hpp"
#include "half_convert.hpp"
#include "parallel.hpp"

namespace clshade {

namespace {

// Samples [first, first + m) of v as three planes, an index i past `last` repeating sample
// first + last (a padded chunk): floats into f, or halves into h when f is null, rebased on `o` in
// double when asked. One loop per input layout, so that the usual interleaved copy (xyz
// floats `stride` apart) compiles to plain strided loads instead of a call per sample. Halves are
// converted a block at a time (half_convert.hpp), from floats gathered on the stack.
template <typename Load>
void copy_planes_with(Load load, std::size_t first, std::size_t m, std::size_t last, bool rebase,
                      const std::array<double, 3>& o, float* const f[3], cl_half* const h[3]) {
  parallel_for(m, [&](std::size_t i0, std::size_t i1) {
    float xyz[3];
    if (f[0] && !rebase && i1 - 1 <= last) {
      for (std::size_t i = i0; i < i1; ++i) {
        load(first + i, xyz);
        f[0][i] = xyz[0];
        f[1][i] = xyz[1];
        f[2][i] = xyz[2];
      }
      return;
    }
    constexpr std::size_t kBlock = 512;
    float block[3][kBlock];
    for (std::size_t b = i0; b < i1; b += kBlock) {
      const std::size_t e = std::min(i1, b + kBlock);
      for (std::size_t i = b; i < e; ++i) {
        load(first + std::min(i, last), xyz);
        for (int j = 0; j < 3; ++j) {
          const float value =
              rebase ? static_cast<float>(static_cast<double>(xyz[j]) - o[j]) : xyz[j];
          if (f[0])
            f[j][i] = value;
          else
            block[j][i - b] = value;
        }
      }
      if (!f[0])
        for (int j = 0; j < 3; ++j) floats_to_halves(block[j], h[j] + b, e - b);
    }
  });
}

void copy_planes(const Vec3Input& v, std::size_t first, std::size_t m, std::size_t last,
                 bool rebase, const std::array<double, 3>& o, float* const f[3],
                 cl_half* const h[3]) {
  if (v.is_planar()) {
    const float *x = v.x, *y = v.y, *z = v.z;
    return copy_planes_with(
        [=](std::size_t i, float* p) {
          p[0] = x[i];
          p[1] = y[i];
          p[2] = z[i];
        },
        first, m, last, rebase, o, f, h);
  }
  const auto address = reinterpret_cast<std::uintptr_t>(v.interleaved_data);
  if (v.stride_bytes % sizeof(float) == 0 && address % alignof(float) == 0) {
    const float* d = v.interleaved_data;
    const std::size_t step = v.stride_bytes / sizeof(float);
    return copy_planes_with(
        [=](std::size_t i, float* p) {
          p[0] = d[i * step];
          p[1] = d[i * step + 1];
          p[2] = d[i * step + 2];
        },
        first, m, last, rebase, o, f, h);
  }
  copy_planes_with([&](std::size_t i, float* p) { v.get(i, p); }, first, m, last, rebase, o, f, h);
}

}  // namespace

// Host-side staging of one chunk, kept alive until the chunk's commands have finished.
struct Stager::Chunk {
  std::vector<float> planes[6];
  std::vector<cl_half> half_planes[6];
  std::vector<std::uint32_t> mat32;
  std::vector<std::uint16_t> mat16;
  std::vector<std::uint8_t> mask;
  cl::Buffer in[6], mat32_buffer, mat16_buffer, mask_buffer, out[4];
  std::vector<float> float_out[4];
  std::vector<cl_half> half_out[4];
  const cl_half* half_back[4] = {};  // where each output's halves were read back to
  std::vector<double> double_out[4];
};

Stager::Stager(Context::Impl& ctx, const Plan& plan, const StageInputs& in, const StageOutputs& out,
               std::size_t budget, std::size_t granule)
    : ctx_(ctx), plan_(plan), in_(in), out_(out) {
  const Samples& s = *in.samples;
  n_ = s.size();
  half_ = plan.config.half_storage;
  dbl_ = plan.config.precision == Precision::Reference;
  const bool cpu = ctx.info.is_cpu;
  direct_in_ = cpu && !half_;
  direct_out_ = cpu && !dbl_ && !half_;
  // Chunk size: as many samples as the memory budget holds, a whole number of granules so that
  // every sample meets the same work-item layout as in a single dispatch.
  const std::size_t in_bytes = half_ ? 2 : 4, out_bytes = dbl_ ? 8 : half_ ? 2 : 4;
  std::size_t per_sample = 6 * in_bytes + (s.material_u32 ? 4 : 0) + (s.material_u16 ? 2 : 0) +
                           ((in.mask || s.mask) ? 1 : 0);
  const float* user[4] = {out.rgb, out.ambient, out.diffuse, out.specular};
  for (int i = 0; i < 4; ++i)
    if (user[i] || (i == 0 && out.rgb_double)) per_sample += 3 * out_bytes;
  if (budget == 0) budget = std::max<std::size_t>(ctx.info.max_alloc_bytes / 4, 1 << 20);
  granule = std::max<std::size_t>(granule, 1);
  const std::size_t chunk = std::max<std::size_t>(budget / per_sample / granule, 1) * granule;
  const std::size_t lanes = plan.config.lanes;
  const std::size_t whole = n_ / lanes * lanes;
  for (std::size_t first = 0; first < whole; first += chunk)
    specs_.push_back(Spec{first, std::min(chunk, whole - first), false});
  if (whole < n_) specs_.push_back(Spec{whole, n_ - whole, true});
  staged_.resize(specs_.size());
  reuse_planes_ = std::count_if(specs_.begin(), specs_.end(),
                                [](const Spec& spec) { return !spec.padded; }) == 1;
}

Stager::~Stager() {
  // Left by an exception between stage() and finish(): commands that read the staging arrays
  // (or the Context's, which the next call rewrites) may still be queued.
  if (staged_.empty()) return;
  try {
    ctx_.queue.finish();
  } catch (...) {  // NOLINT(bugprone-empty-catch): the exception in flight says what failed
  }
}

float* Stager::plane(std::size_t c, int p, std::size_t m) {
  // The usual call has one chunk: its planes are the Context's, kept between calls, since
  // fresh ones cost a page fault and a clear per 4 KiB on every call.
  if (reuse_planes_ && !specs_[c].padded) {
    std::vector<float>& v = ctx_.staging_planes[p];
    if (v.size() < m) v.resize(m);
    return v.data();
  }
  std::vector<float>& v = staged_[c]->planes[p];
  v.resize(m);
  return v.data();
}

cl_half* Stager::half_array(std::size_t c, std::vector<cl_half>& own, std::vector<cl_half>& kept,
                            std::size_t m) {
  std::vector<cl_half>& v = (reuse_planes_ && !specs_[c].padded) ? kept : own;
  if (v.size() < m) v.resize(m);
  return v.data();
}

std::size_t Stager::chunk_device_size(std::size_t c) const {
  return specs_[c].padded ? plan_.config.lanes : specs_[c].count;
}

cl::Buffer Stager::scratch(int slot, std::size_t bytes, cl_mem_flags flags) {
  // With a single chunk (the usual case) device-side buffers are reused across calls: a fresh
  // buffer's pages are faulted in by the kernel that first writes them.
  if (specs_.size() != 1) return cl::Buffer(ctx_.context, flags, bytes);
  auto it = ctx_.scratch.find(slot);
  if (it == ctx_.scratch.end() || it->second.getInfo<CL_MEM_SIZE>() < bytes ||
      it->second.getInfo<CL_MEM_FLAGS>() != flags)
    ctx_.scratch[slot] = cl::Buffer(ctx_.context, flags, bytes);
  return ctx_.scratch[slot];
}

cl::Buffer Stager::read_only(const void* p, std::size_t bytes, bool in_place) const {
  return cl::Buffer(ctx_.context,
                    CL_MEM_READ_ONLY | (in_place ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                    bytes, const_cast<void*>(p));
}

// Positions (a = 0) or normals (a = 1) of chunk c: in place when planar floats on a CPU device
// suffice, else copied (deinterleaved, rebased, rounded to half, padded) into staging planes.
void Stager::stage_vec3(std::size_t c, int a) {
  Chunk& k = *staged_[c];
  const Spec& spec = specs_[c];
  const Vec3Input& v = a == 0 ? in_.samples->positions : in_.samples->normals;
  const std::size_t first = spec.first, m = chunk_device_size(c), last = spec.count - 1;
  auto staged_input = [&](int slot, const void* p, std::size_t bytes) {
    if (ctx_.info.is_cpu) return read_only(p, bytes, true);
    cl::Buffer b = scratch(slot, bytes, CL_MEM_READ_ONLY);
    ctx_.queue.enqueueWriteBuffer(b, CL_FALSE, 0, bytes, p);  // the chunk keeps p alive
    return b;
  };
  const bool rebase = a == 0 && in_.rebase;
  const bool copy = spec.padded || !v.is_planar() || half_ || rebase || !direct_in_;
  cl_half* h[3] = {nullptr, nullptr, nullptr};
  if (half_)
    for (int j = 0; j < 3; ++j)
      h[j] = half_array(c, k.half_planes[3 * a + j], ctx_.staging_half_planes[3 * a + j], m);
  if (copy) {
    const std::array<double, 3> o = rebase ? in_.origin : std::array<double, 3>{0, 0, 0};
    float* f[3] = {nullptr, nullptr, nullptr};
    if (!half_)
      for (int j = 0; j < 3; ++j) f[j] = plane(c, 3 * a + j, m);
    copy_planes(v, first, m, last, rebase, o, f, h);
  }
  const float* src[3] = {v.x, v.y, v.z};
  for (int j = 0; j < 3; ++j) {
    const int p = 3 * a + j;
    if (half_)
      k.in[p] = staged_input(p, h[j], m * 2);
    else if (!copy)
      k.in[p] = read_only(src[j] + first, m * 4, true);
    else
      k.in[p] = staged_input(p, plane(c, p, m), m * 4);
  }
}

// Material indices and the mask of chunk c: in place, or padded with the last sample's.
void Stager::stage_indices(std::size_t c) {
  Chunk& k = *staged_[c];
  const Spec& spec = specs_[c];
  const Samples& s = *in_.samples;
  const std::size_t first = spec.first, m = chunk_device_size(c), last = spec.count - 1;
  const bool cpu = ctx_.info.is_cpu;
  const std::uint8_t* mask = in_.mask ? in_.mask : s.mask;
  if (spec.padded) {
    auto pad = [&](auto* src, auto& dst) {
      dst.resize(m);
      for (std::size_t i = 0; i < m; ++i) dst[i] = src[first + std::min(i, last)];
      return dst.data();
    };
    if (s.material_u32) k.mat32_buffer = read_only(pad(s.material_u32, k.mat32), m * 4, cpu);
    if (s.material_u16) k.mat16_buffer = read_only(pad(s.material_u16, k.mat16), m * 2, cpu);
    if (mask) k.mask_buffer = read_only(pad(mask, k.mask), m, cpu);
  } else {
    if (s.material_u32) k.mat32_buffer = read_only(s.material_u32 + first, m * 4, cpu);
    if (s.material_u16) k.mat16_buffer = read_only(s.material_u16 + first, m * 2, cpu);
    if (mask) k.mask_buffer = read_only(mask + first, m, cpu);
  }
}

// Output buffers of chunk c: the caller's arrays in place on a CPU device (float outputs of a
// whole chunk), else device buffers read back after the kernel.
void Stager::stage_outputs(std::size_t c) {
  Chunk& k = *staged_[c];
  const Spec& spec = specs_[c];
  const std::size_t first = spec.first, m = chunk_device_size(c);
  float* user[4] = {out_.rgb, out_.ambient, out_.diffuse, out_.specular};
  const std::size_t out_bytes = dbl_ ? 8 : half_ ? 2 : 4;
  for (int i = 0; i < 4; ++i) {
    const bool wanted = user[i] || (i == 0 && out_.rgb_double);
    if (!wanted) continue;
    if (direct_out_ && user[i] && !spec.padded)
      k.out[i] = cl::Buffer(ctx_.context, CL_MEM_WRITE_ONLY | CL_MEM_USE_HOST_PTR,
                            3 * m * sizeof(float), user[i] + 3 * first);
    else if (spec.padded)
      k.out[i] = cl::Buffer(ctx_.context, CL_MEM_WRITE_ONLY, 3 * m * out_bytes);
    else
      k.out[i] = scratch(8 + i, 3 * m * out_bytes, CL_MEM_WRITE_ONLY);
  }
}

void Stager::stage(std::size_t c, KernelArgs& args) {
  cl_call([&] {
    staged_[c] = std::make_unique<Chunk>();
    stage_vec3(c, 0);
    stage_vec3(c, 1);
    stage_indices(c);
    stage_outputs(c);
    const Chunk& k = *staged_[c];
    args.dispatch.count = chunk_device_size(c);
    args.px = k.in[0]();
    args.py = k.in[1]();
    args.pz = k.in[2]();
    args.nx = k.in[3]();
    args.ny = k.in[4]();
    args.nz = k.in[5]();
    args.material_u32 = k.mat32_buffer();
    args.material_u16 = k.mat16_buffer();
    args.mask = k.mask_buffer();
    args.rgb = k.out[0]();
    args.ambient = k.out[1]();
    args.diffuse = k.out[2]();
    args.specular = k.out[3]();
    return 0;
  });
}

void Stager::read_back(std::size_t c, const cl::Event& kernel) {
  cl_call([&] {
    Chunk& k = *staged_[c];
    const Spec& spec = specs_[c];
    const std::size_t m = chunk_device_size(c);
    float* user[4] = {out_.rgb, out_.ambient, out_.diffuse, out_.specular};
    std::vector<cl::Event> wait;
    if (kernel()) wait.push_back(kernel);
    for (int i = 0; i < 4; ++i) {
      if (!k.out[i]() || (direct_out_ && user[i] && !spec.padded)) continue;
      void* dst;
      std::size_t bytes;
      if (dbl_) {
        k.double_out[i].resize(3 * m);
        dst = k.double_out[i].data();
        bytes = 3 * m * 8;
      } else if (half_) {
        cl_half* h = half_array(c, k.half_out[i], ctx_.staging_half_out[i], 3 * m);
        k.half_back[i] = h;
        dst = h;
        bytes = 3 * m * 2;
      } else if (spec.padded) {
        k.float_out[i].resize(3 * m);
        dst = k.float_out[i].data();
        bytes = 3 * m * 4;
      } else {
        dst = user[i] + 3 * spec.first;
        bytes = 3 * m * 4;
      }
      // In queue order after the kernel, without blocking the host.
      ctx_.queue.enqueueReadBuffer(k.out[i], CL_FALSE, 0, bytes, dst,
                                   wait.empty() ? nullptr : &wait);
    }
    return 0;
  });
}

void Stager::finish() {
  float* user[4] = {out_.rgb, out_.ambient, out_.diffuse, out_.specular};
  cl_call([&] {
    if (direct_out_) {
      // Mapping makes the device's writes visible in the host arrays (no copy on CPUs).
      for (std::size_t c = 0; c < specs_.size(); ++c) {
        Chunk& k = *staged_[c];
        if (specs_[c].padded) continue;
        for (int i = 0; i < 4; ++i) {
          if (!user[i] || !k.out[i]()) continue;
          void* p = ctx_.queue.enqueueMapBuffer(k.out[i], CL_FALSE, CL_MAP_READ, 0,
                                                3 * chunk_device_size(c) * sizeof(float));
          ctx_.queue.enqueueUnmapMemObject(k.out[i], p);
        }
      }
    }
    ctx_.queue.finish();
    return 0;
  });
  for (std::size_t c = 0; c < specs_.size(); ++c) {
    Chunk& k = *staged_[c];
    const std::size_t base = 3 * specs_[c].first, len = 3 * specs_[c].count;
    for (int i = 0; i < 4; ++i) {
      if (!k.double_out[i].empty()) {
        const std::vector<double>& d = k.double_out[i];
        if (i == 0 && out_.rgb_double)
          std::copy(d.begin(), d.begin() + len, out_.rgb_double + base);
        if (user[i])
          parallel_for(len, [&](std::size_t j0, std::size_t j1) {
            for (std::size_t j = j0; j < j1; ++j) user[i][base + j] = static_cast<float>(d[j]);
          });
      }
      if (const cl_half* h = k.half_back[i]) {
        parallel_for(len, [&](std::size_t j0, std::size_t j1) {
          halves_to_floats(h + j0, user[i] + base + j0, j1 - j0);
        });
      }
      if (!k.float_out[i].empty())
        std::copy(k.float_out[i].begin(), k.float_out[i].begin() + len, user[i] + base);
    }
  }
  staged_.clear();
}

}  // namespace clshade
