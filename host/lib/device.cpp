#include <CL/opencl.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "clshade/errors.hpp"
#include "clshade/opencl_interop.hpp"
#include "context_impl.hpp"
#include "helper_process.hpp"

namespace clshade {

namespace {

const char* kInstallHint =
    "no OpenCL platform found. Install an OpenCL driver, for example PoCL for the CPU: "
    "apt-get install pocl-opencl-icd ocl-icd-libopencl1 (then `clshade devices` lists it)";

std::vector<cl::Platform> platforms() {
  std::vector<cl::Platform> result;
  cl_uint n = 0;
  // The ICD loader answers CL_PLATFORM_NOT_FOUND_KHR when no driver is installed.
  cl_int err = clGetPlatformIDs(0, nullptr, &n);
  if (err == CL_PLATFORM_NOT_FOUND_KHR || (err == CL_SUCCESS && n == 0)) {
    throw DeviceError(kInstallHint);
  }
  if (err != CL_SUCCESS) throw OpenCLError("clGetPlatformIDs", err);
  cl_call([&] { return cl::Platform::get(&result); });
  return result;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool parse_index_pair(const std::string& s, std::size_t& p, std::size_t& d) {
  auto colon = s.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size()) return false;
  auto digits = [](const std::string& t) {
    return !t.empty() &&
           std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c); });
  };
  std::string a = s.substr(0, colon), b = s.substr(colon + 1);
  if (!digits(a) || !digits(b)) return false;
  p = std::stoul(a);
  d = std::stoul(b);
  return true;
}

}  // namespace

DeviceInfo describe_device(const cl::Device& device, std::size_t platform_index,
                           std::size_t device_index) {
  return cl_call([&] {
    DeviceInfo info;
    info.platform_index = platform_index;
    info.device_index = device_index;
    cl::Platform platform(device.getInfo<CL_DEVICE_PLATFORM>());
    info.platform_name = platform.getInfo<CL_PLATFORM_NAME>();
    info.device_name = device.getInfo<CL_DEVICE_NAME>();
    info.driver_version = device.getInfo<CL_DRIVER_VERSION>();
    info.device_version = device.getInfo<CL_DEVICE_VERSION>();
    info.opencl_c_version = device.getInfo<CL_DEVICE_OPENCL_C_VERSION>();
    auto type = device.getInfo<CL_DEVICE_TYPE>();
    info.is_gpu = (type & CL_DEVICE_TYPE_GPU) != 0;
    info.is_cpu = (type & CL_DEVICE_TYPE_CPU) != 0;
    info.has_fp64 = device.getInfo<CL_DEVICE_DOUBLE_FP_CONFIG>() != 0;
    info.compute_units = device.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
    info.preferred_vector_width_float = device.getInfo<CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT>();
    info.native_vector_width_float = device.getInfo<CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT>();
    info.max_work_group_size = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
    info.global_memory_bytes = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
    info.max_alloc_bytes = device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
    // Trailing NULs and spaces in names are common in drivers.
    for (auto* s : {&info.platform_name, &info.device_name, &info.driver_version}) {
      while (!s->empty() && (s->back() == '\0' || s->back() == ' ')) s->pop_back();
    }
    return info;
  });
}

std::string DeviceInfo::describe() const {
  std::ostringstream os;
  os << "platform " << platform_index << " device " << device_index << ": " << platform_name
     << " / " << device_name << " ("
     << (is_gpu   ? "GPU"
         : is_cpu ? "CPU"
                  : "other")
     << ", " << compute_units << " compute units, driver " << driver_version << ")";
  return os.str();
}

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> result;
  auto plats = platforms();
  for (std::size_t p = 0; p < plats.size(); ++p) {
    std::vector<cl::Device> devices;
    try {
      plats[p].getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error& e) {
      if (e.err() == CL_DEVICE_NOT_FOUND) continue;  // a platform with no devices
      throw OpenCLError(e.what(), e.err());
    }
    for (std::size_t d = 0; d < devices.size(); ++d) {
      result.push_back(describe_device(devices[d], p, d));
    }
  }
  if (result.empty()) throw DeviceError(kInstallHint);
  return result;
}

DeviceInfo select_device(const std::string& selector_arg) {
  std::string selector = selector_arg;
  if (selector.empty()) {
    if (const char* env = std::getenv("CLSHADE_DEVICE")) selector = env;
  }
  auto devices = list_devices();
  if (selector.empty()) {
    for (const auto& d : devices)
      if (d.is_gpu) return d;
    for (const auto& d : devices)
      if (d.is_cpu) return d;
    return devices.front();
  }
  std::size_t p = 0, d = 0;
  if (parse_index_pair(selector, p, d)) {
    for (const auto& dev : devices)
      if (dev.platform_index == p && dev.device_index == d) return dev;
  } else {
    std::string want = lower(selector);
    for (const auto& dev : devices) {
      if ((want == "gpu" && dev.is_gpu) || (want == "cpu" && dev.is_cpu)) return dev;
    }
    for (const auto& dev : devices) {
      if (lower(dev.platform_name + " " + dev.device_name).find(want) != std::string::npos)
        return dev;
    }
  }
  std::ostringstream os;
  os << "no OpenCL device matches '" << selector << "' (from "
     << (selector_arg.empty() ? "CLSHADE_DEVICE" : "the device selector")
     << "); use P:D, gpu, cpu or part of a name. Devices:";
  for (const auto& dev : devices) os << "\n  " << dev.describe();
  throw DeviceError(os.str());
}

Context::Context(const std::string& selector) : impl_(std::make_shared<Impl>()) {
  DeviceInfo info = select_device(selector);
  cl_call([&] {
    auto plats = platforms();
    std::vector<cl::Device> devices;
    plats.at(info.platform_index).getDevices(CL_DEVICE_TYPE_ALL, &devices);
    impl_->device = devices.at(info.device_index);
    impl_->context = cl::Context(impl_->device);
    impl_->queue = cl::CommandQueue(impl_->context, impl_->device, CL_QUEUE_PROFILING_ENABLE);
    impl_->profiling = true;
    return 0;
  });
  impl_->info = std::move(info);
}

Context::Context(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;
Context::Context(const Context&) = default;
Context& Context::operator=(const Context&) = default;
Context::Context(Context&&) noexcept = default;
Context& Context::operator=(Context&&) noexcept = default;

const DeviceInfo& Context::device() const { return context_impl(*this).info; }

bool Context::start_background_builder(double wait_seconds) const {
  const Impl& impl = context_impl(*this);
  if (!std::isfinite(wait_seconds) || wait_seconds < 0)
    throw InputError(
        "start_background_builder: wait_seconds must be a finite number of seconds "
        ">= 0 (0: do not wait), not " +
        std::to_string(wait_seconds));
  return start_helper_ahead(impl.info, wait_seconds);
}

Context::Impl& context_impl(const Context& context) {
  if (!context.impl_)
    throw Error(
        "this clshade::Context is empty: it was moved from; use the Context it was moved to, or "
        "make a new one");
  return *context.impl_;
}

Context make_context(std::shared_ptr<Context::Impl> impl) { return Context(std::move(impl)); }

Context adopt_opencl(cl_context context, cl_device_id device, cl_command_queue queue) {
  if (!context || !device || !queue)
    throw InputError("adopt_opencl: null context, device or queue");
  // The three must belong together: a queue of another context would fail only at the first
  // shade, with CL_INVALID_CONTEXT.
  cl_context queue_context = nullptr;
  cl_device_id queue_device = nullptr;
  cl_int err = clGetCommandQueueInfo(queue, CL_QUEUE_CONTEXT, sizeof(queue_context), &queue_context,
                                     nullptr);
  if (err == CL_SUCCESS)
    err =
        clGetCommandQueueInfo(queue, CL_QUEUE_DEVICE, sizeof(queue_device), &queue_device, nullptr);
  if (err != CL_SUCCESS)
    throw InputError(std::string("adopt_opencl: the queue is not a valid command queue (") +
                     opencl_error_name(err) + ")");
  if (queue_context != context)
    throw InputError(
        "adopt_opencl: the queue belongs to another OpenCL context than the one given; create "
        "the queue in that context (or pass the queue's own context)");
  if (queue_device != device)
    throw InputError(
        "adopt_opencl: the queue belongs to another device than the one given; create the "
        "queue for that device (or pass the queue's own device)");
  // Every call relies on the queue's order (staging, then the kernels, then the read-back).
  cl_command_queue_properties properties = 0;
  err = clGetCommandQueueInfo(queue, CL_QUEUE_PROPERTIES, sizeof(properties), &properties, nullptr);
  if (err == CL_SUCCESS && (properties & CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE))
    throw InputError(
        "adopt_opencl: the queue executes out of order (CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE); "
        "clshade needs an in-order queue: create one for it in the same context");
  cl_uint count = 0;
  err = clGetContextInfo(context, CL_CONTEXT_NUM_DEVICES, sizeof(count), &count, nullptr);
  std::vector<cl_device_id> devices(count);
  if (err == CL_SUCCESS && count > 0)
    err = clGetContextInfo(context, CL_CONTEXT_DEVICES, count * sizeof(cl_device_id),
                           devices.data(), nullptr);
  if (err != CL_SUCCESS)
    throw InputError(std::string("adopt_opencl: the context is not a valid context (") +
                     opencl_error_name(err) + ")");
  if (std::find(devices.begin(), devices.end(), device) == devices.end())
    throw InputError("adopt_opencl: the device is not one of the context's devices");
  auto impl = std::make_shared<Context::Impl>();
  cl_call([&] {
    // retainObject = true: the caller keeps its own references.
    impl->context = cl::Context(context, true);
    impl->device = cl::Device(device, true);
    impl->queue = cl::CommandQueue(queue, true);
    auto props = impl->queue.getInfo<CL_QUEUE_PROPERTIES>();
    impl->profiling = (props & CL_QUEUE_PROFILING_ENABLE) != 0;
    return 0;
  });
  // Find the device's indices, for describe(); an unlisted device keeps 0:0.
  std::size_t p_index = 0, d_index = 0;
  for (const auto& info : list_devices()) {
    cl_call([&] {
      auto plats = platforms();
      std::vector<cl::Device> devs;
      plats.at(info.platform_index).getDevices(CL_DEVICE_TYPE_ALL, &devs);
      if (devs.at(info.device_index)() == device) {
        p_index = info.platform_index;
        d_index = info.device_index;
      }
      return 0;
    });
  }
  impl->info = describe_device(impl->device, p_index, d_index);
  return make_context(std::move(impl));
}

cl_context opencl_context(const Context& context) { return context_impl(context).context(); }
cl_command_queue opencl_queue(const Context& context) { return context_impl(context).queue(); }

}  // namespace clshade
