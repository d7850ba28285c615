#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "../opencl_util.hpp"
#include "../timing.hpp"
#include "peers.hpp"

namespace clshade::bench {
namespace {

// Must match naive_light in peers/naive.cl (OpenCL C alignment: float4 on 16 bytes).
struct NaiveLight {
  cl_float4 position, direction, color, ambient, attenuation;
  cl_float exponent;
  cl_uint type, has_cone, pad;
};
static_assert(sizeof(NaiveLight) == 96, "naive_light layout");
static_assert(offsetof(NaiveLight, exponent) == 80, "naive_light layout");

cl_float4 f4(float x, float y, float z, float w = 0.0f) { return cl_float4{{x, y, z, w}}; }
cl_float4 f4(const float v[3]) { return f4(v[0], v[1], v[2]); }

}  // namespace

struct NaiveKernel::Impl {
  ClHandles cl;
  cl::Program program;
};

NaiveKernel::NaiveKernel(Context& context) : impl_(new Impl) {
  try {
    impl_->cl = cl_handles(context);
    const std::string source = bench_kernel_source("naive.cl");
    // A user passes no options; the define only keeps every cache from hitting.
    const std::string options = "-DNAIVE_BUILD_NONCE=" + std::to_string(random_nonce());
    build_program(impl_->cl, source, options, &build_cold_);
    // The same source and options again: PoCL's on-disk cache, what a second process pays.
    impl_->program = build_program(impl_->cl, source, options, &build_warm_);
  } catch (...) {
    delete impl_;
    throw;
  }
}

NaiveKernel::~NaiveKernel() { delete impl_; }

NaiveKernel::Timing NaiveKernel::run(const Scene& scene, const PlanarSamples& in, float* rgb) {
  return cl_checked([&] {
    const auto t0 = std::chrono::steady_clock::now();
    const HostScene s = make_host_scene(scene);
    std::vector<NaiveLight> lights;
    for (const HostLight& l : s.lights) {
      NaiveLight p{};
      p.position = f4(l.pos);
      p.direction = f4(l.dir);
      p.color = f4(l.color);
      p.ambient = f4(l.ambient);
      p.attenuation = f4(l.att_c, l.att_l, l.att_q, l.cos_cutoff);
      p.exponent = l.exponent;
      p.type = l.type == LightType::Directional ? 0u : l.type == LightType::Point ? 1u : 2u;
      p.has_cone = l.has_cone ? 1u : 0u;
      lights.push_back(p);
    }
    if (lights.empty()) lights.push_back(NaiveLight{});

    const cl::Context& ctx = impl_->cl.context;
    cl::CommandQueue& queue = impl_->cl.queue;
    const std::size_t bytes = in.count * sizeof(float);
    const float* planes[6] = {in.px, in.py, in.pz, in.nx, in.ny, in.nz};
    cl::Buffer inputs[6];
    for (int i = 0; i < 6; ++i) {
      inputs[i] = cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes,
                             const_cast<float*>(planes[i]));
    }
    cl::Buffer light_buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                            lights.size() * sizeof(NaiveLight), lights.data());
    cl::Buffer out(ctx, CL_MEM_WRITE_ONLY, 3 * bytes);

    cl::Kernel k(impl_->program, "shade_naive");
    cl_uint a = 0;
    for (auto& b : inputs) k.setArg(a++, b);
    k.setArg(a++, static_cast<cl_uint>(in.count));
    k.setArg(a++, static_cast<cl_uint>(s.lights.size()));
    k.setArg(a++, light_buffer);
    k.setArg(a++, f4(s.eye));
    k.setArg(a++, f4(s.global_ambient));
    k.setArg(a++, f4(s.ka));
    k.setArg(a++, f4(s.kd));
    k.setArg(a++, f4(s.ks));
    k.setArg(a++, f4(s.ke));
    k.setArg(a++, s.shininess);
    k.setArg(a++, static_cast<cl_uint>(s.blinn ? 1u : 0u));
    k.setArg(a++, out);
    cl::Event done;
    queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(in.count), cl::NullRange, nullptr,
                               &done);
    queue.enqueueReadBuffer(out, CL_TRUE, 0, 3 * bytes, rgb);
    Timing t;
    t.kernel_seconds = event_seconds(done);
    t.end_to_end_seconds = seconds_since(t0);
    return t;
  });
}

}  // namespace clshade::bench
