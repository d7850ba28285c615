// clshade/opencl_interop.hpp included after the C++ bindings, at their newest target version;
// enqueue_shade inside a bindings command stream: it waits for a cl::UserEvent given as a
// std::vector<cl::Event>, and the event it returns orders the caller's read.
#define CL_HPP_TARGET_OPENCL_VERSION 300
#include <CL/opencl.hpp>
// clshade's header after the bindings, on purpose.
#include "clshade/opencl_interop.hpp"
#include "samples.hpp"

namespace clshade {
namespace {

TEST(InteropHeaderIncludedAfter, EnqueueShadeWaitsForAUserEventAndOrdersTheReadAfterIt) {
  cl_int err = CL_SUCCESS;
  const cl::Device device = cl::Device::getDefault(&err);
  ASSERT_EQ(err, CL_SUCCESS);
  const cl::Context cl_context(device, nullptr, nullptr, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const cl::CommandQueue queue(cl_context, device, CL_QUEUE_PROFILING_ENABLE, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const Shader shader(adopt_opencl(cl_context(), device(), queue()));

  const Scene scene = embedded_scene("default");
  const SampleBuffer s = interop_header::ground_samples(777);
  const std::size_t n = s.size();
  std::vector<cl::Buffer> planes;
  for (const std::vector<float>* v : {&s.px, &s.py, &s.pz, &s.nx, &s.ny, &s.nz}) {
    planes.emplace_back(cl_context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * sizeof(float),
                        const_cast<float*>(v->data()), &err);
    ASSERT_EQ(err, CL_SUCCESS);
  }
  const cl::Buffer material(cl_context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                            n * sizeof(std::uint32_t),
                            const_cast<std::uint32_t*>(s.material.data()), &err);
  const cl::Buffer rgb(cl_context, CL_MEM_WRITE_ONLY, 3 * n * sizeof(float), nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  DeviceSamples in;
  in.count = n;
  in.px = planes[0];
  in.py = planes[1];
  in.pz = planes[2];
  in.nx = planes[3];
  in.ny = planes[4];
  in.nz = planes[5];
  in.material_u32 = material;
  DeviceOutputs out;
  out.rgb = rgb;

  cl::UserEvent gate(cl_context, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  // Opened whatever happens, so that a failed assertion cannot leave the queue waiting forever.
  struct OpenAtExit {
    cl::UserEvent& event;
    ~OpenAtExit() { event.setStatus(CL_COMPLETE); }
  } open_at_exit{gate};
  // The bindings' own events as the wait list (the cl::Event overload).
  const std::vector<cl::Event> after{gate};
  PendingShade pending = enqueue_shade(shader, scene, in, out, {}, after);
  const std::vector<cl::Event> shaded{cl::Event(pending.event(), true)};
  std::vector<float> got(3 * n);
  cl::Event read;
  ASSERT_EQ(queue.enqueueReadBuffer(rgb, CL_FALSE, 0, got.size() * sizeof(float), got.data(),
                                    &shaded, &read),
            CL_SUCCESS);
  queue.flush();
  EXPECT_NE(shaded[0].getInfo<CL_EVENT_COMMAND_EXECUTION_STATUS>(), CL_COMPLETE)
      << "the shade completed before its wait list";
  ASSERT_EQ(gate.setStatus(CL_COMPLETE), CL_SUCCESS);
  ASSERT_EQ(read.wait(), CL_SUCCESS);
  const ShadeStats stats = pending.wait();
  EXPECT_EQ(stats.samples, n);
  EXPECT_TRUE(stats.kernel_seconds.has_value()) << "the queue profiles";
  interop_header::expect_matches_reference(scene, s, got);
}

}  // namespace
}  // namespace clshade
