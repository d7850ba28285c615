// clshade/opencl_interop.hpp included before the C++ bindings, at their newest target version:
// the header must take the user's version instead of defining its own (which used to give 244
// errors in <CL/opencl.hpp>). cl::Buffer objects go straight into shade_device.
#define CL_HPP_TARGET_OPENCL_VERSION 300
#include "clshade/opencl_interop.hpp"
// The bindings after clshade's header, on purpose.
#include <CL/opencl.hpp>

#include "samples.hpp"

namespace clshade {
namespace {

TEST(InteropHeaderIncludedFirst, ShadesClBuffersOnAnAdoptedBindingsQueue) {
  cl_int err = CL_SUCCESS;
  const cl::Device device = cl::Device::getDefault(&err);
  ASSERT_EQ(err, CL_SUCCESS);
  const cl::Context cl_context(device, nullptr, nullptr, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const cl::CommandQueue queue(cl_context, device, 0, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const Shader shader(adopt_opencl(cl_context(), device(), queue()));

  const Scene scene = embedded_scene("default");
  const SampleBuffer s = interop_header::ground_samples(1001);
  const std::size_t n = s.size();
  auto upload = [&](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    cl::Buffer b(cl_context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(T),
                 const_cast<T*>(v.data()), &err);
    EXPECT_EQ(err, CL_SUCCESS);
    return b;
  };
  const cl::Buffer px = upload(s.px), py = upload(s.py), pz = upload(s.pz);
  const cl::Buffer nx = upload(s.nx), ny = upload(s.ny), nz = upload(s.nz);
  const cl::Buffer material = upload(s.material);
  const cl::Buffer rgb(cl_context, CL_MEM_WRITE_ONLY, 3 * n * sizeof(float), nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);

  DeviceSamples in;
  in.count = n;
  in.px = px;
  in.py = py;
  in.pz = pz;
  in.nx = nx;
  in.ny = ny;
  in.nz = nz;
  in.material_u32 = material;
  DeviceOutputs out;
  out.rgb = rgb;
  EXPECT_EQ(shade_device(shader, scene, in, out).samples, n);

  std::vector<float> got(3 * n);
  ASSERT_EQ(queue.enqueueReadBuffer(rgb, CL_TRUE, 0, got.size() * sizeof(float), got.data()),
            CL_SUCCESS);
  interop_header::expect_matches_reference(scene, s, got);
}

}  // namespace
}  // namespace clshade
