// Shading buffers that stay on the device, in the caller's own command stream: the caller's
// context and queue are adopted, the caller's uploads are enqueue_shade's wait list, and the
// caller's read waits for the event it returns. The buffers stay the caller's to release.
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <clshade/clshade.hpp>
#include <clshade/opencl_interop.hpp>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

static void check(cl_int err, const char* call) {
  if (err != CL_SUCCESS) throw std::runtime_error(call + std::string(" failed"));
}

int main() {
  cl_platform_id platform;
  cl_device_id device;
  cl_int err;
  check(clGetPlatformIDs(1, &platform, nullptr), "clGetPlatformIDs");
  check(clGetDeviceIDs(platform, CL_DEVICE_TYPE_DEFAULT, 1, &device, nullptr), "clGetDeviceIDs");
  cl_context cl = clCreateContext(nullptr, 1, &device, nullptr, nullptr, &err);
  check(err, "clCreateContext");
  cl_command_queue queue = clCreateCommandQueue(cl, device, CL_QUEUE_PROFILING_ENABLE, &err);
  check(err, "clCreateCommandQueue");

  {
    // Retains the three; the last copy of the Context releases them.
    const clshade::Context context = clshade::adopt_opencl(cl, device, queue);
    const clshade::Shader shader(context);
    const clshade::Scene scene = clshade::embedded_scene("default");

    const std::size_t n = 1000;  // samples along a line on the ground, facing up
    std::vector<float> host[6] = {std::vector<float>(n),       std::vector<float>(n, 0.0f),
                                  std::vector<float>(n, 0.0f), std::vector<float>(n, 0.0f),
                                  std::vector<float>(n, 1.0f), std::vector<float>(n, 0.0f)};
    for (std::size_t i = 0; i < n; ++i) host[0][i] = -2.0f + 4.0f * static_cast<float>(i) / n;
    clshade::DeviceSamples samples;
    samples.count = n;
    cl_mem* planes[6] = {&samples.px.mem, &samples.py.mem, &samples.pz.mem,
                         &samples.nx.mem, &samples.ny.mem, &samples.nz.mem};
    std::vector<cl_event> uploads(6);
    for (int k = 0; k < 6; ++k) {
      *planes[k] = clCreateBuffer(cl, CL_MEM_READ_ONLY, n * sizeof(float), nullptr, &err);
      check(err, "clCreateBuffer");
      check(clEnqueueWriteBuffer(queue, *planes[k], CL_FALSE, 0, n * sizeof(float), host[k].data(),
                                 0, nullptr, &uploads[k]),
            "clEnqueueWriteBuffer");
    }
    clshade::DeviceOutputs out;  // 3 floats per sample (3 doubles for Precision::Reference)
    out.rgb = clCreateBuffer(cl, CL_MEM_WRITE_ONLY, 3 * n * sizeof(float), nullptr, &err);
    check(err, "clCreateBuffer");

    clshade::PendingShade pending =
        clshade::enqueue_shade(shader, scene, samples, out, {}, uploads);
    std::vector<float> rgb(3 * n);
    const cl_event shaded = pending.event();  // the PendingShade's until wait()
    check(clEnqueueReadBuffer(queue, out.rgb.mem, CL_FALSE, 0, rgb.size() * sizeof(float),
                              rgb.data(), 1, &shaded, nullptr),
          "clEnqueueReadBuffer");
    const clshade::ShadeStats stats = pending.wait();  // InputError if samples were rejected
    check(clFinish(queue), "clFinish");
    std::printf("%zu samples on the device, kernels %.3f ms; sample 500: %g %g %g\n", stats.samples,
                1e3 * stats.kernel_seconds.value_or(0.0), rgb[1500], rgb[1501], rgb[1502]);

    for (cl_event e : uploads) clReleaseEvent(e);
    for (cl_mem* m : planes) clReleaseMemObject(*m);
    clReleaseMemObject(out.rgb.mem);
  }
  clReleaseCommandQueue(queue);
  clReleaseContext(cl);
  return 0;
}
