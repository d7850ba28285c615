// clshade._core: the C++ API for Python, wrapped by the package in python/clshade/. The package
// checks and converts every argument first; this module takes arrays only in the layout the C++
// API reads (C-contiguous, the exact dtype, in CPU memory), refuses anything else instead of
// converting it, and hands the arrays' own memory to clshade: nothing is copied here. Shading,
// the reference, image and G-buffer I/O run with the GIL released; the arguments' references,
// held by the call, keep their memory alive meanwhile.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>
#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "clshade/clshade.hpp"
#include "clshade/demo.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

// ---------------------------------------------------------------------------------------------
// Exceptions: clshade.Error and its three kinds, each also a subclass of the built-in exception
// a Python caller would catch for it (ValueError for bad input, RuntimeError for the others).

PyObject* g_error = nullptr;
PyObject* g_input_error = nullptr;
PyObject* g_device_error = nullptr;
PyObject* g_opencl_error = nullptr;

PyObject* new_exception(nb::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("clshade.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!cls) throw nb::python_error();
  m.attr(name) = nb::handle(cls);  // the module takes a reference; this one lives forever
  return cls;
}

void make_exceptions(nb::module_& m) {
  g_error = new_exception(m, "Error", PyExc_Exception, "Base of every exception clshade raises.");
  nb::object input_bases = nb::make_tuple(nb::handle(g_error), nb::handle(PyExc_ValueError));
  g_input_error = new_exception(
      m, "InputError", input_bases.ptr(),
      "Bad input: a scene, sample arrays, a G-buffer, an image or an option. The message names "
      "the argument, the file, the JSON path or the sample index, and the offending value.");
  nb::object runtime_bases = nb::make_tuple(nb::handle(g_error), nb::handle(PyExc_RuntimeError));
  g_device_error = new_exception(
      m, "DeviceError", runtime_bases.ptr(),
      "No usable OpenCL platform or device, or a requested device or feature that is missing.");
  g_opencl_error = new_exception(
      m, "OpenCLError", runtime_bases.ptr(),
      "A failing OpenCL call. Attributes: call (the OpenCL function), code (its error code), "
      "build_log and build_options (for program builds; empty otherwise).");
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const clshade::InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const clshade::DeviceError& e) {
      PyErr_SetString(g_device_error, e.what());
    } catch (const clshade::OpenCLError& e) {
      nb::object exc = nb::handle(g_opencl_error)(e.what());
      exc.attr("call") = e.call();
      exc.attr("code") = e.code();
      exc.attr("build_log") = e.build_log();
      exc.attr("build_options") = e.build_options();
      PyErr_SetObject(g_opencl_error, exc.ptr());
    } catch (const clshade::Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });
}

// ---------------------------------------------------------------------------------------------
// Arrays.

using Vec3Array = nb::ndarray<const float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using U16Array = nb::ndarray<const std::uint16_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using U32Array = nb::ndarray<const std::uint32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using U8Array = nb::ndarray<const std::uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using FloatArray = nb::ndarray<const float, nb::c_contig, nb::device::cpu>;
using Vec3Output = nb::ndarray<float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;

// Output memory, allocated before the GIL is released and handed to NumPy afterwards. Aligned
// to 128 bytes, which PoCL needs to use a host array in place; large arrays are also offered
// transparent huge pages (as NumPy does for its own), so that the first writes fault in 2 MiB
// at a time instead of 4 KiB.
//
// Large buffers are recycled: a loop of frames drops each frame's arrays and asks for the same
// sizes again, and memory that NumPy has released keeps its pages, whereas fresh memory costs
// a page fault and a clear per page on every call (about a fifth of the kernel time of a
// 4M-sample frame on a CPU device). The pool keeps at most kPoolBuffers released buffers and
// kPoolBytes in all, the most recently released first; its contents are never read (every
// output element is written by the call that takes a buffer).
class BufferPool {
 public:
  void* take(std::size_t bytes, std::size_t align) {
    const std::size_t rounded = std::max<std::size_t>((bytes + align - 1) / align * align, align);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = free_.begin(); it != free_.end(); ++it) {
        if (it->bytes != rounded) continue;
        void* p = it->p;
        pooled_bytes_ -= it->bytes;
        free_.erase(it);
        live_[p] = rounded;
        return p;
      }
    }
    void* p = std::aligned_alloc(align, rounded);
    if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    if (align >= kHuge) madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure is harmless
#endif
    std::lock_guard<std::mutex> lock(mutex_);
    live_[p] = rounded;
    return p;
  }

  void give(void* p) noexcept {
    if (!p) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = live_.find(p);
    const std::size_t bytes = it == live_.end() ? 0 : it->second;
    if (it != live_.end()) live_.erase(it);
    if (bytes < kPoolMinBytes || bytes > kPoolBytes) {
      std::free(p);
      return;
    }
    try {
      free_.insert(free_.begin(), Entry{p, bytes});
    } catch (...) {
      std::free(p);
      return;
    }
    pooled_bytes_ += bytes;
    while (free_.size() > kPoolBuffers || pooled_bytes_ > kPoolBytes) {
      pooled_bytes_ -= free_.back().bytes;
      std::free(free_.back().p);
      free_.pop_back();
    }
  }

  static constexpr std::size_t kHuge = std::size_t(2) << 20;

 private:
  static constexpr std::size_t kPoolMinBytes = std::size_t(1) << 20;
  static constexpr std::size_t kPoolBuffers = 8;
  static constexpr std::size_t kPoolBytes = std::size_t(1) << 30;
  struct Entry {
    void* p;
    std::size_t bytes;
  };
  std::mutex mutex_;
  std::vector<Entry> free_;
  std::unordered_map<void*, std::size_t> live_;
  std::size_t pooled_bytes_ = 0;
};

// Never destroyed: arrays may outlive the module's teardown at interpreter exit.
BufferPool& pool() {
  static BufferPool* p = new BufferPool;
  return *p;
}

struct FreeBuffer {
  void operator()(void* p) const noexcept { pool().give(p); }
};
using Buffer = std::unique_ptr<void, FreeBuffer>;

Buffer allocate(std::size_t bytes) {
  const std::size_t align = bytes >= 2 * BufferPool::kHuge ? BufferPool::kHuge : 128;
  return Buffer(pool().take(bytes, align));
}

// A NumPy array of shape (rows, cols), or (rows,) for cols == 0, that owns `buffer`.
template <typename T>
nb::object to_numpy(Buffer buffer, std::size_t rows, std::size_t cols) {
  void* p = buffer.release();
  nb::capsule owner(p, [](void* q) noexcept { pool().give(q); });
  const std::size_t shape[2] = {rows, cols};
  return nb::ndarray<nb::numpy, T>(p, cols ? 2 : 1, shape, owner).cast();
}

clshade::Vec3Input vec3(const Vec3Array& a) {
  return clshade::Vec3Input::interleaved(a.data(), a.shape(0), 3 * sizeof(float));
}

clshade::Samples make_samples(const Vec3Array& positions, const Vec3Array& normals,
                              const std::optional<U16Array>& mat16,
                              const std::optional<U32Array>& mat32,
                              const std::optional<U8Array>& mask) {
  clshade::Samples s;
  s.positions = vec3(positions);
  s.normals = vec3(normals);
  if (mat16) {
    s.material_u16 = mat16->data();
    s.material_count = mat16->shape(0);
  }
  if (mat32) {
    s.material_u32 = mat32->data();
    s.material_count = mat32->shape(0);
  }
  if (mask) {
    s.mask = mask->data();
    s.mask_count = mask->shape(0);
  }
  return s;
}

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

// ---------------------------------------------------------------------------------------------
// Devices and contexts.

nb::dict device_dict(const clshade::DeviceInfo& d) {
  nb::dict r;
  r["platform"] = d.platform_name;
  r["name"] = d.device_name;
  r["type"] = d.is_gpu ? "gpu" : d.is_cpu ? "cpu" : "other";
  r["index"] = std::to_string(d.platform_index) + ":" + std::to_string(d.device_index);
  r["driver_version"] = d.driver_version;
  r["device_version"] = d.device_version;
  r["opencl_c_version"] = d.opencl_c_version;
  r["fp64"] = d.has_fp64;
  r["compute_units"] = d.compute_units;
  r["global_memory_bytes"] = d.global_memory_bytes;
  r["max_alloc_bytes"] = d.max_alloc_bytes;
  return r;
}

struct ShadingContext {
  clshade::Context context;
  clshade::Shader shader;
  explicit ShadingContext(const std::string& selector) : context(selector), shader(context) {}
};

nb::dict stats_dict(const clshade::ShadeStats& st) {
  nb::dict r;
  r["samples"] = st.samples;
  r["lights"] = st.lights;
  r["kernel_seconds"] = st.kernel_seconds ? nb::cast(*st.kernel_seconds) : nb::none();
  r["total_seconds"] = st.total_seconds;
  r["build_seconds"] = st.build_seconds;
  r["vector_width"] = st.vector_width;
  r["shape"] = st.vector_width > 1 ? "vector" : "scalar";
  r["nonfinite_samples"] = st.nonfinite_samples;
  r["tiles"] = st.tiles;
  r["mean_lights"] = st.mean_lights;
  r["cull_bound"] = st.cull_bound;
  r["cull_seconds"] = st.cull_seconds;
  r["specialised"] = st.specialised;  // false while WhenReady shades with the generic kernel
  return r;
}

// Returns (outputs, stats): outputs maps "rgb" (and with `terms` "ambient", "diffuse",
// "specular"; with `light_counts` "lights") to new arrays; "rgb" to None where the caller gave
// `rgb_out`, which receives the colour instead.
std::pair<nb::dict, nb::dict> shade(ShadingContext& self, const clshade::Scene& scene,
                                    const Vec3Array& positions, const Vec3Array& normals,
                                    const std::optional<U16Array>& mat16,
                                    const std::optional<U32Array>& mat32,
                                    const std::optional<U8Array>& mask,
                                    const clshade::ShadeOptions& options, bool terms,
                                    bool light_counts, const std::optional<Vec3Output>& rgb_out) {
  const clshade::Samples samples = make_samples(positions, normals, mat16, mat32, mask);
  const std::size_t n = samples.size();
  const std::size_t bytes3 = 3 * n * sizeof(float);
  Buffer rgb, ambient, diffuse, specular, lights;
  clshade::Outputs out;
  if (rgb_out) {
    // Its size is checked by the library (Outputs::rgb holding fewer than 3 N floats).
    out.rgb = clshade::Span<float>(rgb_out->data(), 3 * rgb_out->shape(0));
  } else {
    rgb = allocate(bytes3);
    out.rgb = clshade::Span<float>(static_cast<float*>(rgb.get()), 3 * n);
  }
  if (terms) {
    ambient = allocate(bytes3);
    diffuse = allocate(bytes3);
    specular = allocate(bytes3);
    out.ambient = clshade::Span<float>(static_cast<float*>(ambient.get()), 3 * n);
    out.diffuse = clshade::Span<float>(static_cast<float*>(diffuse.get()), 3 * n);
    out.specular = clshade::Span<float>(static_cast<float*>(specular.get()), 3 * n);
  }
  if (light_counts) {
    lights = allocate(n * sizeof(std::uint32_t));
    out.lights = clshade::Span<std::uint32_t>(static_cast<std::uint32_t*>(lights.get()), n);
  }
  clshade::ShadeStats st;
  {
    nb::gil_scoped_release unlocked;
    st = self.shader.shade(scene, samples, out, options);
  }
  nb::dict outputs;
  outputs["rgb"] = rgb_out ? nb::none() : to_numpy<float>(std::move(rgb), n, 3);
  if (terms) {
    outputs["ambient"] = to_numpy<float>(std::move(ambient), n, 3);
    outputs["diffuse"] = to_numpy<float>(std::move(diffuse), n, 3);
    outputs["specular"] = to_numpy<float>(std::move(specular), n, 3);
  }
  if (light_counts) outputs["lights"] = to_numpy<std::uint32_t>(std::move(lights), n, 0);
  nb::dict stats = stats_dict(st);
  nb::dict addresses;
  addresses["positions"] = address(positions.data());
  addresses["normals"] = address(normals.data());
  if (mat16) addresses["materials"] = address(mat16->data());
  if (mat32) addresses["materials"] = address(mat32->data());
  if (mask) addresses["mask"] = address(mask->data());
  stats["input_addresses"] = addresses;
  return {outputs, stats};
}

nb::dict prepare(ShadingContext& self, const clshade::Scene& scene,
                 const clshade::ShadeOptions& options) {
  clshade::PrepareStats st;
  {
    nb::gil_scoped_release unlocked;
    st = self.shader.prepare(scene, options);
  }
  nb::dict r;
  using Source = clshade::PrepareStats::Source;
  r["source"] = st.source == Source::Memory ? "memory"
                : st.source == Source::Disk ? "disk"
                                            : "built";
  r["seconds"] = st.seconds;
  r["build_seconds"] = st.build_seconds;
  r["first_launch_seconds"] = st.first_launch_seconds;
  r["store_seconds"] = st.store_seconds;
  r["stored"] = st.stored;
  return r;
}

nb::dict reference(const clshade::Scene& scene, const Vec3Array& positions,
                   const Vec3Array& normals, const std::optional<U16Array>& mat16,
                   const std::optional<U32Array>& mat32, const std::optional<U8Array>& mask,
                   bool terms) {
  const clshade::Samples samples = make_samples(positions, normals, mat16, mat32, mask);
  const std::size_t n = samples.size();
  if (normals.shape(0) != n || (samples.has_materials() && samples.material_count != n) ||
      (mask && samples.mask_count != n))
    throw clshade::InputError("shade_reference: sample arrays have mismatched lengths");
  const std::size_t bytes3 = 3 * n * sizeof(double);
  Buffer rgb = allocate(bytes3), ambient, diffuse, specular;
  if (terms) {
    ambient = allocate(bytes3);
    diffuse = allocate(bytes3);
    specular = allocate(bytes3);
  }
  {
    nb::gil_scoped_release unlocked;
    const std::size_t materials = scene.materials().size();
    for (std::size_t i = 0; i < n; ++i) {
      if (samples.has_materials() && samples.material(i) >= materials && !samples.masked_out(i))
        throw clshade::InputError("sample " + std::to_string(i) + ": material index " +
                                  std::to_string(samples.material(i)) + " is beyond the scene's " +
                                  std::to_string(materials) + " materials");
    }
    clshade::shade_reference(
        scene, samples, static_cast<double*>(rgb.get()), static_cast<double*>(ambient.get()),
        static_cast<double*>(diffuse.get()), static_cast<double*>(specular.get()));
  }
  nb::dict r;
  r["rgb"] = to_numpy<double>(std::move(rgb), n, 3);
  if (terms) {
    r["ambient"] = to_numpy<double>(std::move(ambient), n, 3);
    r["diffuse"] = to_numpy<double>(std::move(diffuse), n, 3);
    r["specular"] = to_numpy<double>(std::move(specular), n, 3);
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// G-buffers and images.

// The planar G-buffer as interleaved (N, 3) arrays.
nb::dict gbuffer_dict(const clshade::GBuffer& g) {
  const clshade::SampleBuffer& s = g.samples;
  const std::size_t n = s.size();
  Buffer p = allocate(3 * n * sizeof(float)), nrm = allocate(3 * n * sizeof(float));
  Buffer mat, mask;
  {
    nb::gil_scoped_release unlocked;
    float* pp = static_cast<float*>(p.get());
    float* nn = static_cast<float*>(nrm.get());
    for (std::size_t i = 0; i < n; ++i) {
      pp[3 * i] = s.px[i];
      pp[3 * i + 1] = s.py[i];
      pp[3 * i + 2] = s.pz[i];
      nn[3 * i] = s.nx[i];
      nn[3 * i + 1] = s.ny[i];
      nn[3 * i + 2] = s.nz[i];
    }
  }
  nb::dict r;
  r["positions"] = to_numpy<float>(std::move(p), n, 3);
  r["normals"] = to_numpy<float>(std::move(nrm), n, 3);
  if (!s.material.empty()) {
    mat = allocate(n * sizeof(std::uint32_t));
    std::copy(s.material.begin(), s.material.end(), static_cast<std::uint32_t*>(mat.get()));
    r["materials"] = to_numpy<std::uint32_t>(std::move(mat), n, 0);
  } else {
    r["materials"] = nb::none();
  }
  if (!s.mask.empty()) {
    mask = allocate(n);
    std::copy(s.mask.begin(), s.mask.end(), static_cast<std::uint8_t*>(mask.get()));
    r["mask"] = to_numpy<std::uint8_t>(std::move(mask), n, 0);
  } else {
    r["mask"] = nb::none();
  }
  r["width"] = g.width;
  r["height"] = g.height;
  return r;
}

nb::dict read_gbuffer(const std::string& path) {
  clshade::GBuffer g;
  {
    nb::gil_scoped_release unlocked;
    g = clshade::load_gbuffer_exr(path);
  }
  return gbuffer_dict(g);
}

void write_gbuffer(const std::string& path, const Vec3Array& positions, const Vec3Array& normals,
                   const std::optional<U32Array>& materials, const std::optional<U8Array>& mask,
                   int width, int height) {
  const std::size_t n = positions.shape(0);
  if (width <= 0 || height <= 0 || std::size_t(width) * std::size_t(height) != n ||
      normals.shape(0) != n || (materials && materials->shape(0) != n) ||
      (mask && mask->shape(0) != n))
    throw clshade::InputError("write_gbuffer: arrays of " + std::to_string(n) +
                              " samples do not make a " + std::to_string(width) + " x " +
                              std::to_string(height) + " G-buffer");
  clshade::GBuffer g;
  g.width = width;
  g.height = height;
  clshade::SampleBuffer& s = g.samples;
  s.resize(n);
  const float* p = positions.data();
  const float* nn = normals.data();
  for (std::size_t i = 0; i < n; ++i) {
    s.px[i] = p[3 * i];
    s.py[i] = p[3 * i + 1];
    s.pz[i] = p[3 * i + 2];
    s.nx[i] = nn[3 * i];
    s.ny[i] = nn[3 * i + 1];
    s.nz[i] = nn[3 * i + 2];
  }
  if (materials) s.material.assign(materials->data(), materials->data() + n);
  if (mask) s.mask.assign(mask->data(), mask->data() + n);
  nb::gil_scoped_release unlocked;
  clshade::save_gbuffer_exr(path, g);
}

nb::dict demo_gbuffer(int width, int height, const clshade::Vec3& eye) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw clshade::InputError("demo_gbuffer: width and height must be in [1, 16384], got " +
                              std::to_string(width) + " x " + std::to_string(height));
  clshade::GBuffer g;
  {
    nb::gil_scoped_release unlocked;
    g = clshade::render_demo_gbuffer(width, height, eye);
  }
  return gbuffer_dict(g);
}

// layers: (prefix, array, channels) with the array holding width * height * channels floats.
void write_image(const std::string& path, int width, int height,
                 const std::vector<std::tuple<std::string, FloatArray, int>>& layers) {
  if (width <= 0 || height <= 0)
    throw clshade::InputError("write_image: width and height must be positive, got " +
                              std::to_string(width) + " x " + std::to_string(height));
  std::vector<clshade::ImageLayer> image_layers;
  for (const auto& [prefix, array, channels] : layers) {
    const std::size_t want = std::size_t(width) * std::size_t(height) * std::size_t(channels);
    if (array.size() != want)
      throw clshade::InputError("write_image: layer '" + prefix + "' holds " +
                                std::to_string(array.size()) + " values; " + std::to_string(width) +
                                " x " + std::to_string(height) + " x " + std::to_string(channels) +
                                " needs " + std::to_string(want));
    image_layers.push_back(clshade::ImageLayer{prefix, array.data(), channels});
  }
  nb::gil_scoped_release unlocked;
  clshade::write_image(path, width, height, image_layers);
}

// ---------------------------------------------------------------------------------------------
// Option names that the C++ API spells as enums without parse functions of its own, named as the
// clshade tool names them.

clshade::NonFinitePolicy parse_nonfinite(const std::string& name) {
  if (name == "reject") return clshade::NonFinitePolicy::Reject;
  if (name == "zero") return clshade::NonFinitePolicy::ShadeAsZero;
  throw clshade::InputError("nonfinite: unknown policy '" + name + "' (use reject or zero)");
}
const char* nonfinite_name(clshade::NonFinitePolicy p) {
  return p == clshade::NonFinitePolicy::Reject ? "reject" : "zero";
}
clshade::OriginMode parse_origin_mode(const std::string& name) {
  if (name == "none") return clshade::OriginMode::None;
  if (name == "given") return clshade::OriginMode::Given;
  if (name == "auto") return clshade::OriginMode::Auto;
  throw clshade::InputError("origin_mode: unknown mode '" + name + "' (use none, given or auto)");
}
const char* origin_mode_name(clshade::OriginMode m) {
  return m == clshade::OriginMode::None    ? "none"
         : m == clshade::OriginMode::Given ? "given"
                                           : "auto";
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "clshade's C++ API; use the clshade package, which checks and converts arguments.";
  m.attr("__version__") = CLSHADE_VERSION;
  make_exceptions(m);

  m.def("devices", [] {
    std::vector<clshade::DeviceInfo> list;
    {
      nb::gil_scoped_release unlocked;
      list = clshade::list_devices();
    }
    nb::list r;
    for (const clshade::DeviceInfo& d : list) r.append(device_dict(d));
    return r;
  });

  nb::class_<clshade::Scene>(m, "Scene")
      .def_static("from_json_file", &clshade::Scene::from_json_file, "path"_a)
      .def_static("from_json_string", &clshade::Scene::from_json_string, "text"_a,
                  "source_name"_a = "<string>")
      .def_static("embedded", &clshade::embedded_scene, "name"_a)
      .def_static("embedded_names", &clshade::embedded_scene_names)
      .def("to_json", [](const clshade::Scene& s) { return clshade::scene_to_json(s.desc()); })
      .def_prop_ro("light_count", [](const clshade::Scene& s) { return s.lights().size(); })
      .def_prop_ro("material_count", [](const clshade::Scene& s) { return s.materials().size(); })
      .def_prop_ro("eye", [](const clshade::Scene& s) { return s.eye(); });

  using Options = clshade::ShadeOptions;
  nb::class_<Options>(m, "ShadeOptions")
      .def(nb::init<>())
      .def_prop_rw(
          "precision", [](const Options& o) { return clshade::to_string(o.precision); },
          [](Options& o, const std::string& v) { o.precision = clshade::parse_precision(v); })
      .def_prop_rw(
          "shape", [](const Options& o) { return clshade::to_string(o.shape); },
          [](Options& o, const std::string& v) { o.shape = clshade::parse_kernel_shape(v); })
      .def_prop_rw(
          "specialise", [](const Options& o) { return clshade::to_string(o.specialise); },
          [](Options& o, const std::string& v) { o.specialise = clshade::parse_specialise(v); })
      .def_prop_rw(
          "nonfinite", [](const Options& o) { return nonfinite_name(o.nonfinite); },
          [](Options& o, const std::string& v) { o.nonfinite = parse_nonfinite(v); })
      .def_prop_rw(
          "origin_mode", [](const Options& o) { return origin_mode_name(o.origin_mode); },
          [](Options& o, const std::string& v) { o.origin_mode = parse_origin_mode(v); })
      .def_rw("origin", &Options::origin)
      .def_rw("half_storage", &Options::half_storage)
      .def_rw("vector_width", &Options::vector_width)
      .def_rw("memory_budget_bytes", &Options::memory_budget_bytes)
      .def_rw("cull_threshold", &Options::cull_threshold)
      .def_rw("cull_tile_size", &Options::cull_tile_size)
      .def_rw("image_width", &Options::image_width)
      .def_rw("cull_normal_cone", &Options::cull_normal_cone);

  nb::class_<ShadingContext>(m, "Context")
      .def(
          "__init__",
          [](ShadingContext* self, const std::string& selector) {
            nb::gil_scoped_release unlocked;
            new (self) ShadingContext(selector);
          },
          "selector"_a)
      .def_prop_ro("device",
                   [](const ShadingContext& c) { return device_dict(c.context.device()); })
      .def("shade", &shade, "scene"_a, "positions"_a.noconvert(), "normals"_a.noconvert(),
           "materials_u16"_a.noconvert().none(), "materials_u32"_a.noconvert().none(),
           "mask"_a.noconvert().none(), "options"_a, "terms"_a, "light_counts"_a,
           "rgb_out"_a.noconvert().none())
      .def("prepare", &prepare, "scene"_a, "options"_a)
      .def(
          "start_background_builder",
          [](const ShadingContext& c, double wait_seconds) {
            nb::gil_scoped_release unlocked;  // it may wait for the helper's start-up
            return c.context.start_background_builder(wait_seconds);
          },
          "wait_seconds"_a);

  m.def("shade_reference", &reference, "scene"_a, "positions"_a.noconvert(),
        "normals"_a.noconvert(), "materials_u16"_a.noconvert().none(),
        "materials_u32"_a.noconvert().none(), "mask"_a.noconvert().none(), "terms"_a);
  m.def("set_background_builder_path", &clshade::set_background_builder_path, "path"_a);
  m.def("background_builder_path", &clshade::background_builder_path);
  m.def("read_gbuffer", &read_gbuffer, "path"_a);
  m.def("write_gbuffer", &write_gbuffer, "path"_a, "positions"_a.noconvert(),
        "normals"_a.noconvert(), "materials"_a.noconvert().none(), "mask"_a.noconvert().none(),
        "width"_a, "height"_a);
  m.def("demo_gbuffer", &demo_gbuffer, "width"_a, "height"_a, "eye"_a);
  m.def("write_image", &write_image, "path"_a, "width"_a, "height"_a, "layers"_a.noconvert());
}
