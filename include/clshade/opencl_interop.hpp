// Sharing OpenCL objects with clshade: adopt your own context and queue, and shade buffers that
// stay on the device. This is the only public header that needs the OpenCL headers.
#pragma once

#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120  // clshade needs OpenCL 1.2 only
#endif
#include <CL/cl.h>

#include <cstddef>

#include "clshade/context.hpp"
#include "clshade/shader.hpp"

namespace clshade {

// Wraps an existing context, device and queue (retained, released when the Context dies).
// The queue must belong to the context and the device.
Context adopt_opencl(cl_context context, cl_device_id device, cl_command_queue queue);

cl_context opencl_context(Context& context);
cl_command_queue opencl_queue(Context& context);

// Device-resident samples: six planar float arrays of `count` floats each, optional uint32
// material indices and an optional uchar mask (0 = background).
struct DeviceSamples {
  std::size_t count = 0;
  cl_mem px = nullptr, py = nullptr, pz = nullptr;
  cl_mem nx = nullptr, ny = nullptr, nz = nullptr;
  cl_mem material_u32 = nullptr;
  cl_mem mask = nullptr;
};

// Device-resident outputs: interleaved RGB float32 (3 floats per sample); the separate terms
// are optional. For Precision::Reference the buffers hold doubles instead of floats.
struct DeviceOutputs {
  cl_mem rgb = nullptr;
  cl_mem ambient = nullptr, diffuse = nullptr, specular = nullptr;
};

// Enqueues the shading on the context's queue and waits for it. Material indices are clamped to
// the table on the device (no out-of-bounds read); they are not validated on the host.
ShadeStats shade_device(Shader& shader, const Scene& scene, const DeviceSamples& samples,
                        const DeviceOutputs& out, const ShadeOptions& options = {});

}  // namespace clshade
