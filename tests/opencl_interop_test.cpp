// Adopting a user's OpenCL context and queue, and shading buffers that stay on the device.
#include "clshade/opencl_interop.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>

#include "clshade/clshade.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

cl_mem upload(cl_context ctx, const std::vector<float>& v) {
  cl_int err;
  cl_mem m = clCreateBuffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(float),
                            const_cast<float*>(v.data()), &err);
  EXPECT_EQ(err, CL_SUCCESS);
  return m;
}

TEST(OpenclInterop, AdoptedQueueShadesDeviceBuffersLikeHostArrays) {
  // The user's own objects, made with the plain C API and no profiling on the queue.
  cl_platform_id platform;
  ASSERT_EQ(clGetPlatformIDs(1, &platform, nullptr), CL_SUCCESS);
  cl_device_id device;
  ASSERT_EQ(clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 1, &device, nullptr), CL_SUCCESS);
  cl_int err;
  cl_context user_ctx = clCreateContext(nullptr, 1, &device, nullptr, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  cl_command_queue user_queue = clCreateCommandQueue(user_ctx, device, 0, &err);
  ASSERT_EQ(err, CL_SUCCESS);

  // The references the user holds now (the queue holds one of its own on some drivers).
  cl_uint user_refs = 0;
  ASSERT_EQ(clGetContextInfo(user_ctx, CL_CONTEXT_REFERENCE_COUNT, sizeof(user_refs), &user_refs,
                             nullptr),
            CL_SUCCESS);

  std::mt19937 rng(41);
  Scene scene = test::random_scene(rng, {1, 2, 2, SpecularModel::Phong, false, 3});
  SampleBuffer s = test::random_samples(rng, 333, 3);
  const std::size_t n = s.size();
  {
    Context ctx = adopt_opencl(user_ctx, device, user_queue);
    cl_uint adopted_refs = 0;
    ASSERT_EQ(clGetContextInfo(user_ctx, CL_CONTEXT_REFERENCE_COUNT, sizeof(adopted_refs),
                               &adopted_refs, nullptr),
              CL_SUCCESS);
    EXPECT_GT(adopted_refs, user_refs) << "adopt_opencl must retain the context it wraps";
    EXPECT_EQ(opencl_context(ctx), user_ctx);
    EXPECT_EQ(opencl_queue(ctx), user_queue);
    Shader shader(ctx);

    DeviceSamples ds;
    ds.count = n;
    ds.px = upload(user_ctx, s.px);
    ds.py = upload(user_ctx, s.py);
    ds.pz = upload(user_ctx, s.pz);
    ds.nx = upload(user_ctx, s.nx);
    ds.ny = upload(user_ctx, s.ny);
    ds.nz = upload(user_ctx, s.nz);
    ds.material_u32 = clCreateBuffer(user_ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 4,
                                     s.material.data(), &err);
    DeviceOutputs dout;
    dout.rgb = clCreateBuffer(user_ctx, CL_MEM_READ_WRITE, 3 * n * sizeof(float), nullptr, &err);
    ShadeStats stats = shade_device(shader, scene, ds, dout);
    EXPECT_EQ(stats.samples, n);
    EXPECT_FALSE(stats.kernel_seconds.has_value());  // the queue has no profiling: no kernel time

    std::vector<float> on_device(3 * n), on_host(3 * n);
    clEnqueueReadBuffer(user_queue, dout.rgb.mem, CL_TRUE, 0, 3 * n * sizeof(float),
                        on_device.data(), 0, nullptr, nullptr);
    Outputs out;
    out.rgb = on_host;
    shader.shade(scene, s.view(), out);
    // Same device, same program, same inputs: the same bits.
    for (std::size_t k = 0; k < 3 * n; ++k) ASSERT_EQ(on_device[k], on_host[k]) << "element " << k;

    for (const DeviceBuffer& m :
         {ds.px, ds.py, ds.pz, ds.nx, ds.ny, ds.nz, ds.material_u32, dout.rgb})
      clReleaseMemObject(m.mem);
  }
  // Every reference the Context and its programs, kernels and buffers took is given back, and
  // none of the user's: exactly the count from before the adoption. The driver may release what
  // a finished command retained on one of its own threads, a little after the command ends
  // (PoCL under load: 14 references still held just after the Context was gone, 2 a moment
  // later), so the count is read until it settles; a leak never does.
  clFinish(user_queue);
  cl_uint refs = 0;
  for (int tries = 0; tries < 500; ++tries) {
    ASSERT_EQ(clGetContextInfo(user_ctx, CL_CONTEXT_REFERENCE_COUNT, sizeof(refs), &refs, nullptr),
              CL_SUCCESS);
    if (refs == user_refs) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(refs, user_refs) << "references still held 5 s after the Context was destroyed";
  clReleaseCommandQueue(user_queue);
  clReleaseContext(user_ctx);
}

TEST(OpenclInterop, NullObjectsAreRejected) {
  EXPECT_THROW(adopt_opencl(nullptr, nullptr, nullptr), InputError);
}

}  // namespace
}  // namespace clshade
