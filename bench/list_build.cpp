#include "list_build.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "clshade/light_lists.hpp"
#include "opencl_util.hpp"
#include "timing.hpp"

namespace clshade::bench {

nlohmann::ordered_json measure_list_build(Context& context, const Scene& scene,
                                          const Samples& samples, std::size_t image_width,
                                          int repetitions) {
  // The library's own tiles and lists at T = 0, with its default tile size.
  ShadeOptions options;
  options.cull_threshold = 0.0;
  options.image_width = image_width;
  LightLists first = build_light_lists(scene, samples, options);
  const std::size_t tiles = first.tiles;
  const std::size_t light_count = scene.lights().size();

  ClHandles cl = cl_handles(context);
  cl::Program program =
      build_program(cl, bench_kernel_source("tile_lists.cl"), "-cl-std=CL1.2", nullptr);
  cl::Kernel kernel(program, "tile_range_lists");
  std::vector<cl_float> lights(4 * std::max<std::size_t>(light_count, 1));
  for (std::size_t i = 0; i < light_count; ++i) {
    const Light& l = scene.lights()[i];
    for (int k = 0; k < 3; ++k) lights[4 * i + k] = l.position[k];
    // A directional light reaches every tile: no range.
    lights[4 * i + 3] = l.type != LightType::Directional && l.range > 0.0f ? l.range : INFINITY;
  }
  const cl_uint capacity = static_cast<cl_uint>(std::max<std::size_t>(light_count, 1));

  std::vector<double> host_s, device_s;
  std::size_t host_entries = 0, device_entries = 0;
  for (int r = 0; r < repetitions; ++r) {
    const LightLists lists = r == 0 ? std::move(first) : build_light_lists(scene, samples, options);
    host_s.push_back(lists.list_seconds);
    host_entries = 0;
    for (std::uint32_t c : lists.counts) host_entries += c;

    // The device: tile boxes from the host (as the host builder computes them), then the range
    // test of every pair and the per-tile counts back; the lists stay on the device.
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<cl_float> boxes(lists.boxes.begin(), lists.boxes.end());
    std::vector<cl_uint> counts(tiles);
    cl_checked([&] {
      cl::Buffer box_buf(cl.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                         boxes.size() * sizeof(cl_float), boxes.data());
      cl::Buffer light_buf(cl.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                           lights.size() * sizeof(cl_float), lights.data());
      cl::Buffer list_buf(cl.context, CL_MEM_WRITE_ONLY, tiles * capacity * sizeof(cl_uint));
      cl::Buffer count_buf(cl.context, CL_MEM_WRITE_ONLY, tiles * sizeof(cl_uint));
      kernel.setArg(0, box_buf);
      kernel.setArg(1, light_buf);
      kernel.setArg(2, static_cast<cl_uint>(light_count));
      kernel.setArg(3, capacity);
      kernel.setArg(4, list_buf);
      kernel.setArg(5, count_buf);
      cl.queue.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(tiles), cl::NullRange);
      cl.queue.enqueueReadBuffer(count_buf, CL_TRUE, 0, tiles * sizeof(cl_uint), counts.data());
      return 0;
    });
    device_s.push_back(seconds_since(t0));
    device_entries = 0;
    for (cl_uint c : counts) device_entries += c;
  }
  nlohmann::ordered_json j;
  j["description"] =
      "light lists at T = 0 for the target's tiles: the library's host builder (blocks of 16 "
      "tiles, then each tile; every host core) against a device kernel with one work-item per "
      "tile testing every light (tile boxes from the host, lists left on the device)";
  j["tiles"] = tiles;
  j["host_ms_median"] = 1e3 * Summary::of(host_s).median;
  j["device_ms_median"] = 1e3 * Summary::of(device_s).median;
  j["host_entries"] = host_entries;
  j["device_entries"] = device_entries;
  return j;
}

}  // namespace clshade::bench
