// The API used wrongly, as a new user would: each misuse ends in the documented exception, whose
// message says what to do, and leaves the outputs as they were where the API promises it; or,
// for lifetimes, simply works. Device buffers are made with the plain OpenCL C API, as a user's
// own code would make them.
#define CL_TARGET_OPENCL_VERSION 120
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "clshade/clshade.hpp"
#include "clshade/image_io.hpp"
#include "clshade/opencl_interop.hpp"
#include "clshade/program_cache.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

constexpr float kSentinel = -7.0f;
const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

// The message of the E that `f` throws; a failure (and "") when it throws nothing or another
// exception.
template <typename E, typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw another exception type: " << e.what();
    return "";
  }
  ADD_FAILURE() << "threw nothing";
  return "";
}

#define EXPECT_HAS(message, fragment) \
  EXPECT_NE((message).find(fragment), std::string::npos) << "message: " << (message)

void expect_untouched(const std::vector<float>& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i)
    ASSERT_EQ(v[i], kSentinel) << what << "[" << i << "] was written despite the error";
}

Scene small_scene(std::uint32_t seed, int materials = 2) {
  std::mt19937 rng(seed);
  return test::random_scene(rng, {1, 2, 1, SpecularModel::Phong, false, materials});
}

// Each channel of `got` (3 floats per sample) against the double reference `ref`, within the
// precise mode's documented bound (docs/NUMERICS.md): 64 * 2^-23 * (1 + p) * |ref| + 2^-24, p the
// largest shininess or spot exponent. Independent of both shading paths.
void expect_within_precise_bound(const Scene& scene, const std::vector<float>& got,
                                 const std::vector<double>& ref, const std::string& what) {
  ASSERT_EQ(got.size(), ref.size()) << what;
  const double p = test::largest_exponent(scene);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const double tol =
        64.0 * std::ldexp(1.0, -23) * (1.0 + p) * std::abs(ref[k]) + std::ldexp(1.0, -24);
    ASSERT_LE(std::abs(got[k] - ref[k]), tol)
        << what << ": sample " << k / 3 << " channel " << k % 3 << ": got " << got[k]
        << ", reference " << ref[k];
  }
}

void expect_matches_reference(const Scene& scene, const SampleBuffer& s,
                              const std::vector<float>& got, const char* what) {
  std::vector<double> ref(3 * s.size());
  shade_reference(scene, s.view(), ref.data());
  expect_within_precise_bound(scene, got, ref, what);
}

std::vector<float> shade_on_host(const Shader& shader, const Scene& scene, const SampleBuffer& s,
                                 const ShadeOptions& options = {}) {
  OutputBuffer out;
  out.resize(s.size());
  shader.shade(scene, s.view(), out.view(), options);
  return out.rgb;
}

// --- OpenCL objects a user's code would make ------------------------------------------------

cl_device_id device_of(cl_context context) {
  cl_device_id device = nullptr;
  EXPECT_EQ(clGetContextInfo(context, CL_CONTEXT_DEVICES, sizeof(device), &device, nullptr),
            CL_SUCCESS);
  return device;
}

// A buffer the test owns.
class Mem {
 public:
  Mem(cl_context context, std::size_t bytes, const void* data = nullptr) {
    cl_int err = CL_SUCCESS;
    mem_ = clCreateBuffer(context, CL_MEM_READ_WRITE | (data ? CL_MEM_COPY_HOST_PTR : 0), bytes,
                          const_cast<void*>(data), &err);
    EXPECT_EQ(err, CL_SUCCESS) << "clCreateBuffer of " << bytes << " bytes";
  }
  template <typename T>
  Mem(cl_context context, const std::vector<T>& v) : Mem(context, v.size() * sizeof(T), v.data()) {}
  ~Mem() {
    if (mem_) clReleaseMemObject(mem_);
  }
  Mem(Mem&& o) noexcept : mem_(std::exchange(o.mem_, nullptr)) {}
  Mem(const Mem&) = delete;
  Mem& operator=(const Mem&) = delete;
  Mem& operator=(Mem&&) = delete;
  cl_mem get() const { return mem_; }

  template <typename T>
  std::vector<T> read(cl_command_queue queue, std::size_t count) const {
    std::vector<T> v(count);
    EXPECT_EQ(clEnqueueReadBuffer(queue, mem_, CL_TRUE, 0, count * sizeof(T), v.data(), 0, nullptr,
                                  nullptr),
              CL_SUCCESS);
    return v;
  }

 private:
  cl_mem mem_ = nullptr;
};

// A SampleBuffer's arrays as device buffers of `context`.
struct DeviceSampleBuffers {
  DeviceSampleBuffers(cl_context c, const SampleBuffer& s)
      : px(c, s.px), py(c, s.py), pz(c, s.pz), nx(c, s.nx), ny(c, s.ny), nz(c, s.nz) {
    if (!s.material.empty()) material = std::make_unique<Mem>(c, s.material);
    if (!s.mask.empty()) mask = std::make_unique<Mem>(c, s.mask);
  }
  DeviceSamples view(std::size_t count) const {
    DeviceSamples d;
    d.count = count;
    d.px = px.get();
    d.py = py.get();
    d.pz = pz.get();
    d.nx = nx.get();
    d.ny = ny.get();
    d.nz = nz.get();
    if (material) d.material_u32 = material->get();
    if (mask) d.mask = mask->get();
    return d;
  }
  Mem px, py, pz, nx, ny, nz;
  std::unique_ptr<Mem> material, mask;
};

// A context and queue of the user's own on the shared context's device.
struct UserOpenCL {
  explicit UserOpenCL(cl_command_queue_properties properties = 0) {
    device = device_of(opencl_context(test::context()));
    cl_int err = CL_SUCCESS;
    context = clCreateContext(nullptr, 1, &device, nullptr, nullptr, &err);
    EXPECT_EQ(err, CL_SUCCESS);
    queue = clCreateCommandQueue(context, device, properties, &err);
    EXPECT_EQ(err, CL_SUCCESS);
  }
  ~UserOpenCL() {
    if (queue) clReleaseCommandQueue(queue);
    if (context) clReleaseContext(context);
  }
  UserOpenCL(const UserOpenCL&) = delete;
  UserOpenCL& operator=(const UserOpenCL&) = delete;
  cl_device_id device = nullptr;
  cl_context context = nullptr;
  cl_command_queue queue = nullptr;
};

// A user event that is always completed by the end of the test, so that a failing assertion
// cannot leave a queue waiting on it forever.
class Gate {
 public:
  explicit Gate(cl_context context) {
    cl_int err = CL_SUCCESS;
    event_ = clCreateUserEvent(context, &err);
    EXPECT_EQ(err, CL_SUCCESS);
  }
  ~Gate() {
    open();
    clReleaseEvent(event_);
  }
  Gate(const Gate&) = delete;
  Gate& operator=(const Gate&) = delete;
  cl_event event() const { return event_; }
  void open() {
    if (!opened_) clSetUserEventStatus(event_, CL_COMPLETE);
    opened_ = true;
  }

 private:
  cl_event event_ = nullptr;
  bool opened_ = false;
};

cl_int status_of(cl_event event) {
  cl_int status = CL_QUEUED;
  EXPECT_EQ(
      clGetEventInfo(event, CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof(status), &status, nullptr),
      CL_SUCCESS);
  return status;
}

// --- Lifetimes --------------------------------------------------------------------------------

// A moved-from Context used to be a null pointer that the next call dereferenced (SIGSEGV).
TEST(MisuseLifetime, ShadingThroughAMovedFromContextThrowsError) {
  Context context;
  Context moved_to(std::move(context));
  EXPECT_FALSE(context.valid());  // NOLINT(bugprone-use-after-move): the point of the test
  EXPECT_TRUE(moved_to.valid());
  const std::string m = message_of<Error>([&] { Shader shader(context); });
  EXPECT_HAS(m, "moved from");
  EXPECT_HAS(m, "use the Context it was moved to, or make a new one");
  EXPECT_HAS(message_of<Error>([&] { opencl_context(context); }), "moved from");
  EXPECT_HAS(message_of<Error>([&] { opencl_queue(context); }), "moved from");
  // Move assignment empties its source the same way.
  Context assigned = moved_to;
  Context other;
  other = std::move(assigned);
  EXPECT_HAS(message_of<Error>([&] { Shader shader(assigned); }), "moved from");
}

TEST(MisuseLifetime, DeviceOfAMovedFromContextThrowsError) {
  Context context;
  const std::string name = context.device().device_name;
  Context moved_to = std::move(context);
  EXPECT_HAS(message_of<Error>([&] { context.device(); }), "moved from");
  EXPECT_EQ(moved_to.device().device_name, name);
}

// A Shader shares its Context: moving the caller's copy away, or destroying it, used to leave
// the Shader with a dangling pointer (SIGSEGV at the next shade). Same device, same program,
// same inputs: the same bits as a Shader over a live Context.
TEST(MisuseLifetime, ShaderWhoseContextWasMovedFromOrDestroyedStillShades) {
  const Scene scene = small_scene(3);
  std::mt19937 rng(4);
  const SampleBuffer s = test::random_samples(rng, 301, 2);
  const std::vector<float> live = shade_on_host(Shader(test::context()), scene, s);

  Context moved_from;
  const Shader after_move(moved_from);
  const Context moved_to = std::move(moved_from);
  EXPECT_EQ(shade_on_host(after_move, scene, s), live);

  auto destroyed = std::make_unique<Context>();
  const Shader after_destruction(*destroyed);
  destroyed.reset();
  EXPECT_EQ(shade_on_host(after_destruction, scene, s), live);
  EXPECT_TRUE(after_destruction.context().valid());
}

// A Shader moves as its Context does: the moved-from one holds an empty Context, and each of
// its entry points must throw Error saying so rather than reach for the OpenCL objects.
TEST(MisuseLifetime, AMovedFromShaderThrowsErrorAtEveryEntryPoint) {
  const Scene scene = small_scene(7);
  std::mt19937 rng(8);
  const SampleBuffer s = test::random_samples(rng, 257, 2);
  Shader shader(test::context());
  const Shader moved_to(std::move(shader));
  OutputBuffer out;
  out.resize(s.size());
  // NOLINTBEGIN(bugprone-use-after-move): the point of the test
  EXPECT_HAS(message_of<Error>([&] { shader.shade(scene, s.view(), out.view()); }), "moved from");
  EXPECT_HAS(message_of<Error>([&] { shader.prepare(scene); }), "moved from");
  EXPECT_HAS(message_of<Error>([&] { shader.kernel_options(scene); }), "moved from");
  const cl_context cl = opencl_context(test::context());
  DeviceSampleBuffers in(cl, s);
  Mem rgb(cl, 3 * s.size() * sizeof(float));
  DeviceOutputs dout;
  dout.rgb = rgb.get();
  EXPECT_HAS(message_of<Error>([&] { enqueue_shade(shader, scene, in.view(s.size()), dout); }),
             "moved from");
  EXPECT_HAS(message_of<Error>([&] { shade_device(shader, scene, in.view(s.size()), dout); }),
             "moved from");
  // NOLINTEND(bugprone-use-after-move)
  EXPECT_EQ(shade_on_host(moved_to, scene, s), shade_on_host(Shader(test::context()), scene, s));
}

// A shade in flight holds the Context too: its queue and programs must outlive the Shader and
// the caller's Context until wait().
TEST(MisuseLifetime, PendingShadeOutlivesItsShaderAndContext) {
  const Scene scene = small_scene(5);
  std::mt19937 rng(6);
  const SampleBuffer s = test::random_samples(rng, 257, 2);
  auto context = std::make_unique<Context>();
  auto shader = std::make_unique<Shader>(*context);
  const cl_context cl = opencl_context(*context);
  DeviceSampleBuffers in(cl, s);
  Mem rgb(cl, std::vector<float>(3 * s.size(), kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  PendingShade pending = enqueue_shade(*shader, scene, in.view(s.size()), out);
  shader.reset();
  context.reset();
  EXPECT_EQ(pending.wait().samples, s.size());
  // The buffers keep their context alive; a queue of the test's own reads the result.
  cl_int err = CL_SUCCESS;
  cl_command_queue queue = clCreateCommandQueue(cl, device_of(cl), 0, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  expect_matches_reference(scene, s, rgb.read<float>(queue, 3 * s.size()), "rgb");
  clReleaseCommandQueue(queue);
}

// --- shade_device: buffer sizes, contexts, precision -----------------------------------------

class MisuseDevice : public testing::Test {
 protected:
  void SetUp() override {
    scene_ = std::make_unique<Scene>(small_scene(11));
    std::mt19937 rng(12);
    samples_ = test::random_samples(rng, kCount, 2);
    cl_ = opencl_context(test::context());
    queue_ = opencl_queue(test::context());
  }
  // Shading `in` into `out` must throw an InputError containing `fragment` from the call
  // itself, before anything is enqueued.
  void expect_rejected(const DeviceSamples& in, const DeviceOutputs& out,
                       const std::string& fragment, const ShadeOptions& options = {}) {
    Shader shader(test::context());
    EXPECT_HAS(message_of<InputError>([&] { shade_device(shader, *scene_, in, out, options); }),
               fragment);
  }
  static constexpr std::size_t kCount = 1000;
  std::unique_ptr<Scene> scene_;
  SampleBuffer samples_;
  cl_context cl_ = nullptr;
  cl_command_queue queue_ = nullptr;
};

// Used to be `munmap_chunk(): invalid pointer` and SIGABRT: the kernel wrote 3N floats into N.
TEST_F(MisuseDevice, RgbBufferOfNFloatsInsteadOf3NIsRejected) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  expect_rejected(in.view(kCount), out,
                  "shade_device: rgb holds 4000 bytes; 1000 samples need 12000 (3 floats each)");
  expect_untouched(rgb.read<float>(queue_, kCount), "rgb");
  // A separate term too short is named the same way.
  Mem rgb_ok(cl_, std::vector<float>(3 * kCount, kSentinel));
  Mem diffuse(cl_, std::vector<float>(3 * kCount - 3, kSentinel));
  out.rgb = rgb_ok.get();
  out.diffuse = diffuse.get();
  expect_rejected(in.view(kCount), out, "diffuse holds 11988 bytes; 1000 samples need 12000");
  expect_untouched(rgb_ok.read<float>(queue_, 3 * kCount), "rgb");
}

// Used to return normally, reading and writing past the buffers' ends.
TEST_F(MisuseDevice, CountLargerThanTheBuffersIsRejected) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  expect_rejected(in.view(100000), out,
                  "shade_device: px holds 4000 bytes; 100000 samples need 400000 (1 float each)");
  expect_untouched(rgb.read<float>(queue_, 3 * kCount), "rgb");
}

// Used to return normally with -nan and garbage: the reference precision writes doubles.
TEST_F(MisuseDevice, ReferencePrecisionWithFloatSizedOutputsIsRejected) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  ShadeOptions reference;
  reference.precision = Precision::Reference;
  expect_rejected(in.view(kCount), out,
                  "rgb holds 12000 bytes; 1000 samples need 24000 (3 doubles each, for precision "
                  "'reference')",
                  reference);
  expect_untouched(rgb.read<float>(queue_, 3 * kCount), "rgb");
}

// Used to be accepted (and then undefined behaviour in the driver).
TEST_F(MisuseDevice, BuffersOfAnotherOpenCLContextAreRejected) {
  UserOpenCL other;
  DeviceSampleBuffers in(cl_, samples_);
  DeviceSampleBuffers foreign_in(other.context, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  Mem foreign_rgb(other.context, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = foreign_rgb.get();
  const char* fix =
      "belongs to another OpenCL context than the shader's; create it in "
      "opencl_context(shader.context())";
  expect_rejected(in.view(kCount), out, std::string("rgb ") + fix);
  expect_untouched(foreign_rgb.read<float>(other.queue, 3 * kCount), "rgb");
  out.rgb = rgb.get();
  DeviceSamples mixed = in.view(kCount);
  mixed.nz = foreign_in.nz.get();
  expect_rejected(mixed, out, std::string("nz ") + fix);
  expect_untouched(rgb.read<float>(queue_, 3 * kCount), "rgb");
}

TEST_F(MisuseDevice, NullBuffersAreRejectedByName) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  DeviceSamples missing = in.view(kCount);
  missing.py = nullptr;
  expect_rejected(missing, out, "shade_device: the py buffer is null");
  expect_rejected(in.view(kCount), DeviceOutputs{}, "the rgb output buffer is null");
  expect_untouched(rgb.read<float>(queue_, 3 * kCount), "rgb");
}

// A call of 0 samples used to return before any check: a buffer of another context or a
// host-only option passed, to fail only at the first real frame. Null buffers stay allowed,
// since 0 samples need none.
TEST_F(MisuseDevice, ZeroSamplesAreCheckedLikeAnyOtherCall) {
  UserOpenCL other;
  DeviceSampleBuffers in(cl_, samples_);
  Mem foreign_rgb(other.context, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = foreign_rgb.get();
  expect_rejected(in.view(0), out, "rgb belongs to another OpenCL context than the shader's");
  ShadeOptions half;
  half.half_storage = true;
  expect_rejected(DeviceSamples{}, DeviceOutputs{}, "half storage takes host arrays", half);
  const Shader shader(test::context());
  EXPECT_EQ(shade_device(shader, *scene_, DeviceSamples{}, DeviceOutputs{}).samples, 0u);
  expect_untouched(foreign_rgb.read<float>(other.queue, 3 * kCount), "rgb");
}

// Options that need the samples on the host would otherwise be ignored silently.
TEST_F(MisuseDevice, HostOnlyOptionsAreRejected) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  ShadeOptions half;
  half.half_storage = true;
  expect_rejected(in.view(kCount), out, "half storage takes host arrays", half);
  ShadeOptions culled;
  culled.cull_threshold = 0.0;
  expect_rejected(in.view(kCount), out, "light culling takes host arrays (Shader::shade)", culled);
  ShadeOptions automatic;
  automatic.origin_mode = OriginMode::Auto;
  expect_rejected(in.view(kCount), out, "give positions relative to an origin", automatic);
  ShadeOptions bad_origin;
  bad_origin.origin_mode = OriginMode::Given;
  bad_origin.origin = {0.0, std::nan(""), 0.0};
  expect_rejected(in.view(kCount), out, "ShadeOptions::origin", bad_origin);
  expect_untouched(rgb.read<float>(queue_, 3 * kCount), "rgb");
}

// The device path does not validate material indices (they are on the device); it promises to
// clamp them to the table instead of reading past it.
TEST_F(MisuseDevice, MaterialIndicesBeyondTheTableAreClampedToTheLastMaterial) {
  SampleBuffer beyond = samples_;
  SampleBuffer last = samples_;
  for (std::size_t i = 0; i < kCount; ++i) {
    beyond.material[i] = i % 2 ? 1000000u : 2u;  // the table has 2 materials
    last.material[i] = 1u;
  }
  DeviceSampleBuffers in(cl_, beyond);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  shade_device(Shader(test::context()), *scene_, in.view(kCount), out);
  expect_matches_reference(*scene_, last, rgb.read<float>(queue_, 3 * kCount), "rgb");
}

// --- shade_device: non-finite samples, checked on the device ---------------------------------

class MisuseDeviceNonFinite : public MisuseDevice {
 protected:
  void SetUp() override {
    MisuseDevice::SetUp();
    // 1001 samples: the vector shape's last work-item is short, so the last bad sample sits in
    // the part shaded through padded buffers.
    std::mt19937 rng(13);
    samples_ = test::random_samples(rng, kN, 2);
    samples_.py[17] = kNaN;
    samples_.nz[500] = kInf;
    samples_.px[1000] = -kInf;
    samples_.mask.assign(kN, 1);
    samples_.nx[300] = kNaN;  // masked out: never looked at, not counted
    samples_.mask[300] = 0;
  }
  static constexpr std::size_t kN = 1001;
};

// Used to give 1.87e38 per channel and nonfinite_samples = 0 whatever the policy said.
TEST_F(MisuseDeviceNonFinite, RejectThrowsFromWaitWithTheCountAndFirstIndexAndWritesNothing) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kN, kSentinel));
  Mem ambient(cl_, std::vector<float>(3 * kN, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  out.ambient = ambient.get();
  PendingShade pending = enqueue_shade(Shader(test::context()), *scene_, in.view(kN), out);
  const std::string m = message_of<InputError>([&] { pending.wait(); });
  EXPECT_HAS(m, "3 samples have non-finite positions or normals; the first is sample 17");
  EXPECT_HAS(m, "NonFinitePolicy::ShadeAsZero");
  expect_untouched(rgb.read<float>(queue_, 3 * kN), "rgb");
  expect_untouched(ambient.read<float>(queue_, 3 * kN), "ambient");
}

TEST_F(MisuseDeviceNonFinite, ShadeAsZeroGivesThoseSamplesZeroAndCountsThem) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kN, kSentinel));
  Mem diffuse(cl_, std::vector<float>(3 * kN, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  out.diffuse = diffuse.get();
  ShadeOptions zero;
  zero.nonfinite = NonFinitePolicy::ShadeAsZero;
  const ShadeStats stats = shade_device(Shader(test::context()), *scene_, in.view(kN), out, zero);
  EXPECT_EQ(stats.nonfinite_samples, 3u);
  const std::vector<float> got = rgb.read<float>(queue_, 3 * kN);
  const std::vector<float> got_diffuse = diffuse.read<float>(queue_, 3 * kN);
  for (std::size_t i : {17u, 500u, 1000u, 300u}) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(got[3 * i + c], 0.0f) << "rgb of sample " << i;
      EXPECT_EQ(got_diffuse[3 * i + c], 0.0f) << "diffuse of sample " << i;
    }
  }
  // The others are shaded as usual: the reference with the bad samples masked out.
  SampleBuffer masked = samples_;
  for (std::size_t i : {17u, 500u, 1000u}) {
    masked.mask[i] = 0;
    masked.px[i] = masked.py[i] = masked.pz[i] = masked.nx[i] = masked.ny[i] = masked.nz[i] = 0;
  }
  expect_matches_reference(*scene_, masked, got, "rgb");
}

// --- shade_device: samples that end in a short work-item --------------------------------------

// The whole work-items and the padded last one used to share one list of the work-items left to
// the general kernel, which then shaded the whole part's entries with the padded buffers, far
// past their end. Several materials per work-item put nearly every work-item on that list.
TEST_F(MisuseDevice, ShortLastWorkItemWithSeveralMaterialsMatchesTheReference) {
  std::mt19937 rng(14);
  const Scene scene = small_scene(15, 4);
  for (std::size_t n : {1001u, 1013u, 17u, 3u}) {
    const SampleBuffer s = test::random_samples(rng, n, 4);
    DeviceSampleBuffers in(cl_, s);
    Mem rgb(cl_, std::vector<float>(3 * n, kSentinel));
    Mem ambient(cl_, std::vector<float>(3 * n, kSentinel));
    Mem specular(cl_, std::vector<float>(3 * n, kSentinel));
    DeviceOutputs out;
    out.rgb = rgb.get();
    out.ambient = ambient.get();
    out.specular = specular.get();
    shade_device(Shader(test::context()), scene, in.view(n), out);
    expect_matches_reference(scene, s, rgb.read<float>(queue_, 3 * n), "rgb");
    std::vector<double> ref_rgb(3 * n), ref_ambient(3 * n), ref_diffuse(3 * n), ref_specular(3 * n);
    shade_reference(scene, s.view(), ref_rgb.data(), ref_ambient.data(), ref_diffuse.data(),
                    ref_specular.data());
    // The terms are held to the same bound as the beauty.
    const std::string of = " of " + std::to_string(n) + " samples";
    expect_within_precise_bound(scene, ambient.read<float>(queue_, 3 * n), ref_ambient,
                                "ambient" + of);
    expect_within_precise_bound(scene, specular.read<float>(queue_, 3 * n), ref_specular,
                                "specular" + of);
  }
}

// --- enqueue_shade in the user's command stream ----------------------------------------------

// The samples are written by the user's own queue after a user event; enqueue_shade gets the
// writes' events as its wait list. If it did not wait, it would shade the NaNs the buffers start
// with (and reject them), or complete before the gate opens.
TEST_F(MisuseDevice, EnqueueShadeWaitsForItsWaitListAndItsEventCompletesAfterTheOutputs) {
  const std::size_t n = 1001;
  std::mt19937 rng(16);
  const SampleBuffer s = test::random_samples(rng, n, 0);
  const SampleBuffer nans = [&] {
    SampleBuffer b;
    b.resize(n);
    for (auto* v : {&b.px, &b.py, &b.pz, &b.nx, &b.ny, &b.nz}) v->assign(n, kNaN);
    return b;
  }();
  DeviceSampleBuffers in(cl_, nans);
  Mem rgb(cl_, std::vector<float>(3 * n, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();

  cl_int err = CL_SUCCESS;
  cl_command_queue user_queue = clCreateCommandQueue(cl_, device_of(cl_), 0, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  std::vector<cl_event> writes;
  std::vector<float> read_back(3 * n, kSentinel);
  cl_event read_done = nullptr;
  {
    Gate gate(cl_);
    const std::vector<float>* src[6] = {&s.px, &s.py, &s.pz, &s.nx, &s.ny, &s.nz};
    const Mem* dst[6] = {&in.px, &in.py, &in.pz, &in.nx, &in.ny, &in.nz};
    for (int k = 0; k < 6; ++k) {
      cl_event e = nullptr;
      const cl_event gate_event = gate.event();
      ASSERT_EQ(clEnqueueWriteBuffer(user_queue, dst[k]->get(), CL_FALSE, 0, n * sizeof(float),
                                     src[k]->data(), 1, &gate_event, &e),
                CL_SUCCESS);
      writes.push_back(e);
    }
    clFlush(user_queue);
    PendingShade pending =
        enqueue_shade(Shader(test::context()), *scene_, in.view(n), out, {}, writes);
    ASSERT_NE(pending.event(), nullptr);
    // The user's read of the result, after the returned event, in the user's own queue.
    const cl_event shaded = pending.event();
    ASSERT_EQ(clEnqueueReadBuffer(user_queue, rgb.get(), CL_FALSE, 0, 3 * n * sizeof(float),
                                  read_back.data(), 1, &shaded, &read_done),
              CL_SUCCESS);
    clFlush(user_queue);
    clFlush(queue_);
    // Nothing may complete while the gate is shut: watched for a while, long enough for an
    // unblocked shade of a thousand samples to finish many times over.
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
    while (std::chrono::steady_clock::now() < until) {
      ASSERT_NE(status_of(shaded), CL_COMPLETE) << "the shade ran before its wait list";
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    gate.open();
    ASSERT_EQ(clWaitForEvents(1, &read_done), CL_SUCCESS);
    EXPECT_EQ(pending.wait().samples, n);
    EXPECT_EQ(pending.event(), nullptr) << "the event belongs to the PendingShade until wait()";
  }
  expect_matches_reference(*scene_, s, read_back, "rgb read after the returned event");
  for (cl_event e : writes) clReleaseEvent(e);
  clReleaseEvent(read_done);
  clReleaseCommandQueue(user_queue);
}

// Both used to fail inside the driver, halfway through the call (OpenCLError).
TEST_F(MisuseDevice, WaitListWithANullEventOrAnEventOfAnotherContextIsRejected) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  const Shader shader(test::context());
  EXPECT_HAS(message_of<InputError>(
                 [&] { enqueue_shade(shader, *scene_, in.view(kCount), out, {}, {nullptr}); }),
             "enqueue_shade: wait_list[0] is null");
  UserOpenCL other;
  Gate foreign(other.context);
  Gate own(cl_);
  EXPECT_HAS(
      message_of<InputError>([&] {
        enqueue_shade(shader, *scene_, in.view(kCount), out, {}, {own.event(), foreign.event()});
      }),
      "wait_list[1] belongs to another OpenCL context than the shader's");
  expect_untouched(rgb.read<float>(queue_, 3 * kCount), "rgb");
}

// The non-blocking read of the call's counts used to target memory the PendingShade owned, which
// the driver wrote after it was freed when the PendingShade was dropped unwaited (ASan reports
// the driver's copy as heap-use-after-free).
TEST_F(MisuseDevice, PendingShadeDroppedBeforeItsCommandsRunLetsThemComplete) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, std::vector<float>(3 * kCount, kSentinel));
  DeviceOutputs out;
  out.rgb = rgb.get();
  {
    Gate gate(cl_);
    { enqueue_shade(Shader(test::context()), *scene_, in.view(kCount), out, {}, {gate.event()}); }
    gate.open();
    ASSERT_EQ(clFinish(queue_), CL_SUCCESS);
  }
  expect_matches_reference(*scene_, samples_, rgb.read<float>(queue_, 3 * kCount), "rgb");
}

TEST_F(MisuseDevice, WaitingTwiceOrOnAnEmptyPendingShadeThrowsError) {
  DeviceSampleBuffers in(cl_, samples_);
  Mem rgb(cl_, 3 * kCount * sizeof(float));
  DeviceOutputs out;
  out.rgb = rgb.get();
  PendingShade pending = enqueue_shade(Shader(test::context()), *scene_, in.view(kCount), out);
  pending.wait();
  EXPECT_HAS(message_of<Error>([&] { pending.wait(); }), "called twice");
  PendingShade moved_to = std::move(pending);
  EXPECT_HAS(message_of<Error>([&] { pending.wait(); }), "nothing to wait for");
  PendingShade empty;
  EXPECT_EQ(empty.event(), nullptr);
  EXPECT_HAS(message_of<Error>([&] { empty.wait(); }), "nothing to wait for");
}

// cl::Buffer is used through DeviceBuffer's template constructor; the C++ bindings' own types
// are covered by tests/interop_header/ (a different CL_HPP_TARGET_OPENCL_VERSION).

// --- adopt_opencl ----------------------------------------------------------------------------

// Used to be accepted, then failed at the first shade with CL_INVALID_CONTEXT.
TEST(MisuseAdopt, QueueOfAnotherContextIsRejected) {
  UserOpenCL mine, theirs;
  const std::string m =
      message_of<InputError>([&] { adopt_opencl(mine.context, mine.device, theirs.queue); });
  EXPECT_HAS(m, "adopt_opencl: the queue belongs to another OpenCL context than the one given");
  EXPECT_HAS(m, "create the queue in that context");
}

// Two sub-devices of the one CPU device stand in for two devices.
TEST(MisuseAdopt, QueueOfAnotherDeviceIsRejected) {
  const cl_device_id root = device_of(opencl_context(test::context()));
  const cl_device_partition_property halves[] = {CL_DEVICE_PARTITION_EQUALLY, 1, 0};
  cl_device_id sub[2] = {nullptr, nullptr};
  cl_uint made = 0;
  if (clCreateSubDevices(root, halves, 2, sub, &made) != CL_SUCCESS || made < 2)
    GTEST_SKIP() << "the device cannot be split into two sub-devices";
  cl_int err = CL_SUCCESS;
  cl_context both = clCreateContext(nullptr, 2, sub, nullptr, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  cl_command_queue queue = clCreateCommandQueue(both, sub[1], 0, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  const std::string m = message_of<InputError>([&] { adopt_opencl(both, sub[0], queue); });
  EXPECT_HAS(m, "adopt_opencl: the queue belongs to another device than the one given");
  EXPECT_HAS(m, "create the queue for that device");
  clReleaseCommandQueue(queue);
  clReleaseContext(both);
  for (cl_device_id d : sub) clReleaseDevice(d);
}

// Every call relies on its commands running in the order they were enqueued.
TEST(MisuseAdopt, OutOfOrderQueueIsRejected) {
  UserOpenCL mine;
  cl_int err = CL_SUCCESS;
  cl_command_queue queue =
      clCreateCommandQueue(mine.context, mine.device, CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE, &err);
  if (err != CL_SUCCESS) GTEST_SKIP() << "the device has no out-of-order queues";
  EXPECT_HAS(message_of<InputError>([&] { adopt_opencl(mine.context, mine.device, queue); }),
             "clshade needs an in-order queue");
  clReleaseCommandQueue(queue);
}

// kernel_seconds used to be wall time, silently, on a queue that cannot profile.
TEST(MisuseAdopt, KernelTimeIsAbsentWithoutProfilingAndPresentWithIt) {
  const Scene scene = small_scene(21);
  std::mt19937 rng(22);
  const SampleBuffer s = test::random_samples(rng, 500, 2);
  for (const bool profiling : {false, true}) {
    SCOPED_TRACE(profiling ? "profiling queue" : "queue without profiling");
    UserOpenCL user(profiling ? CL_QUEUE_PROFILING_ENABLE : 0);
    const Shader shader(adopt_opencl(user.context, user.device, user.queue));
    DeviceSampleBuffers in(user.context, s);
    Mem rgb(user.context, 3 * s.size() * sizeof(float));
    DeviceOutputs out;
    out.rgb = rgb.get();
    const ShadeStats device = shade_device(shader, scene, in.view(s.size()), out);
    OutputBuffer host;
    host.resize(s.size());
    const ShadeStats on_host = shader.shade(scene, s.view(), host.view());
    EXPECT_EQ(device.kernel_seconds.has_value(), profiling);
    EXPECT_EQ(on_host.kernel_seconds.has_value(), profiling);
    // Kernels that ran take some device time.
    if (profiling) {
      EXPECT_GT(device.kernel_seconds.value_or(0.0), 0.0);
      EXPECT_GT(on_host.kernel_seconds.value_or(0.0), 0.0);
    }
  }
}

// --- prepare() -------------------------------------------------------------------------------

// Without prepare(), the first shade of a new program pays for its build and first launch, and
// build_seconds must say so on both paths (a build nonce makes each a real compile).
TEST(MisusePrepare, AColdShadeCountsItsCompileInBuildSeconds) {
  const Context context;
  const Shader shader(context);
  const Scene scene = small_scene(33);
  std::mt19937 rng(34);
  const SampleBuffer s = test::random_samples(rng, 501, 2);
  ShadeOptions options;
  options.specialise = Specialise::Always;  // the scene's own program, built by this call
  options.build_nonce = std::random_device{}() | 1u;
  OutputBuffer out;
  out.resize(s.size());
  const ProgramCacheCounters before = program_cache_counters();
  const ShadeStats host = shader.shade(scene, s.view(), out.view(), options);
  ASSERT_GT(program_cache_counters().builds, before.builds) << "the shade must have compiled";
  EXPECT_GT(host.build_seconds, 0.0);
  EXPECT_LE(host.build_seconds, host.total_seconds);

  options.build_nonce += 2;  // another program for the device path
  const cl_context cl = opencl_context(context);
  DeviceSampleBuffers in(cl, s);
  Mem rgb(cl, 3 * s.size() * sizeof(float));
  DeviceOutputs dout;
  dout.rgb = rgb.get();
  const ProgramCacheCounters mid = program_cache_counters();
  const ShadeStats device = shade_device(shader, scene, in.view(s.size()), dout, options);
  ASSERT_GT(program_cache_counters().builds, mid.builds) << "the device shade must have compiled";
  EXPECT_GT(device.build_seconds, 0.0);
  EXPECT_LE(device.build_seconds, device.total_seconds);
}

// A cold prepare used to leave the driver's compile at the first launch to the first shade
// (1.14 s, with build_seconds 0). A build nonce makes the prepare a real compile every run.
TEST(MisusePrepare, PrepareThenTheFirstShadeCompilesNothingOnEitherPath) {
  const Context context;  // its own: nothing of the shared context's programs in memory
  const Shader shader(context);
  const Scene scene = small_scene(31);
  std::mt19937 rng(32);
  const SampleBuffer s = test::random_samples(rng, 1001, 2);
  ShadeOptions options;
  options.build_nonce = std::random_device{}() | 1u;

  const ProgramCacheCounters before = program_cache_counters();
  const PrepareStats prepared = shader.prepare(scene, options);
  const ProgramCacheCounters ready = program_cache_counters();
  ASSERT_EQ(prepared.source, PrepareStats::Source::Built);
  ASSERT_GT(ready.builds, before.builds)
      << "the prepare must have compiled for the test to mean anything";
  // What it spent is counted where it was spent: the build from source and the driver's compile
  // at the first launch, each part of the whole.
  EXPECT_GT(prepared.build_seconds, 0.0);
  EXPECT_GT(prepared.first_launch_seconds, 0.0);
  EXPECT_GE(prepared.seconds, prepared.build_seconds + prepared.first_launch_seconds);

  OutputBuffer out;
  out.resize(s.size());
  const ShadeStats host = shader.shade(scene, s.view(), out.view(), options);
  EXPECT_EQ(host.build_seconds, 0.0);

  const cl_context cl = opencl_context(context);
  DeviceSampleBuffers in(cl, s);
  Mem rgb(cl, 3 * s.size() * sizeof(float));
  DeviceOutputs dout;
  dout.rgb = rgb.get();
  const ShadeStats device = shade_device(shader, scene, in.view(s.size()), dout, options);
  EXPECT_EQ(device.build_seconds, 0.0) << "the device path's validation kernel was compiled late";

  const ProgramCacheCounters after = program_cache_counters();
  EXPECT_EQ(after.builds, ready.builds);
  EXPECT_EQ(after.disk_loads, ready.disk_loads);
  EXPECT_EQ(after.build_seconds, ready.build_seconds);
}

// --- the host path ---------------------------------------------------------------------------

class MisuseHost : public testing::Test {
 protected:
  void SetUp() override {
    scene_ = std::make_unique<Scene>(small_scene(41));
    std::mt19937 rng(42);
    samples_ = test::random_samples(rng, kN, 2);
    rgb_.assign(3 * kN, kSentinel);
  }
  void expect_rejected(const Samples& view, const Outputs& out, const std::string& fragment,
                       const ShadeOptions& options = {}) {
    const Shader shader(test::context());
    EXPECT_HAS(message_of<InputError>([&] { shader.shade(*scene_, view, out, options); }),
               fragment);
    expect_untouched(rgb_, "rgb");
  }
  Outputs rgb_out() {
    Outputs o;
    o.rgb = rgb_;
    return o;
  }
  static constexpr std::size_t kN = 100;
  std::unique_ptr<Scene> scene_;
  SampleBuffer samples_;
  std::vector<float> rgb_;
};

// Used to be a SIGSEGV: the output's size was trusted from a separate field.
TEST_F(MisuseHost, RgbArrayOfNFloatsInsteadOf3NIsRejectedNamingTheLengthNeeded) {
  std::vector<float> short_rgb(kN, kSentinel);
  Outputs out;
  out.rgb = short_rgb;
  expect_rejected(samples_.view(), out,
                  "Outputs::rgb holds 100 floats; this call needs 300 (3 per sample for 100 "
                  "samples)");
  expect_untouched(short_rgb, "the short rgb");
}

TEST_F(MisuseHost, SeparateTermsAndLightCountsTooShortAreRejected) {
  std::vector<float> specular(3 * kN - 1, kSentinel);
  std::vector<std::uint32_t> lights(kN - 1, 7u);
  Outputs out = rgb_out();
  out.specular = specular;
  expect_rejected(samples_.view(), out, "Outputs::specular holds 299 floats; this call needs 300");
  expect_untouched(specular, "specular");
  out = rgb_out();
  out.lights = lights;
  expect_rejected(samples_.view(), out, "Outputs::lights holds 99 counts; this call needs 100");
  for (std::uint32_t v : lights) ASSERT_EQ(v, 7u);
}

TEST_F(MisuseHost, EmptyOutputsWithSamplesAreRejected) {
  expect_rejected(samples_.view(), Outputs{}, "no output array (Outputs::rgb is empty)");
  Outputs null_data;
  null_data.rgb = Span<float>(nullptr, 3 * kN);  // a size without an array is no array
  expect_rejected(samples_.view(), null_data, "Outputs::rgb is empty");
  Outputs zero_size;
  zero_size.rgb = Span<float>(rgb_.data(), 0);
  expect_rejected(samples_.view(), zero_size, "Outputs::rgb holds 0 floats; this call needs 300");
}

// Used to be a SIGSEGV: only the x array was checked for null.
TEST_F(MisuseHost, PlanarInputWithANullArrayIsRejectedByName) {
  Samples view = samples_.view();
  view.positions = Vec3Input::planar(samples_.px.data(), nullptr, samples_.pz.data(), kN);
  expect_rejected(view, rgb_out(), "positions: the y array is null for 100 samples");
  view = samples_.view();
  view.normals = Vec3Input::planar(samples_.nx.data(), samples_.ny.data(), nullptr, kN);
  expect_rejected(view, rgb_out(), "normals: the z array is null");
  // The host reference checks the same way.
  std::vector<double> ref(3 * kN, -7.0);
  EXPECT_HAS(message_of<InputError>([&] { shade_reference(*scene_, view, ref.data()); }),
             "normals: the z array is null");
}

// The factory refuses a stride under 3 floats; a hand-built Vec3Input used to read overlapping
// (stride 4) or repeated (stride 0) elements, and past the array's end.
TEST_F(MisuseHost, InterleavedStrideUnderThreeFloatsIsRejected) {
  std::vector<float> xyz(3 * kN, 0.5f);
  EXPECT_HAS(message_of<InputError>([&] { Vec3Input::interleaved(xyz.data(), kN, 8); }),
             "stride of 8 bytes is smaller than 3 floats");
  for (std::size_t stride : {0u, 4u, 11u}) {
    Samples view = samples_.view();
    view.normals = Vec3Input{};
    view.normals.interleaved_data = xyz.data();
    view.normals.stride_bytes = stride;
    view.normals.count = kN;
    expect_rejected(view, rgb_out(),
                    "normals: an interleaved stride of " + std::to_string(stride) +
                        " bytes is smaller than 3 floats");
  }
}

TEST_F(MisuseHost, InterleavedCountsThatDisagreeAreRejected) {
  std::vector<float> xyz(3 * kN, 0.5f), xyzw(4 * (kN - 1), 0.5f), ragged(3 * kN + 2, 0.5f);
  Samples view;
  view.positions = Vec3Input::interleaved(xyz);
  view.normals = Vec3Input::interleaved(xyzw, 4);
  expect_rejected(view, rgb_out(), "mismatched lengths: positions 100, normals 99");
  EXPECT_HAS(message_of<InputError>([&] { Vec3Input::interleaved(ragged); }),
             "302 floats is not a whole number of 3-component elements");
  EXPECT_HAS(message_of<InputError>([&] { Vec3Input::interleaved(xyz, 2); }),
             "not a whole number of 2-component elements");
  std::vector<float> y_short(kN - 1);
  EXPECT_HAS(message_of<InputError>([&] { Vec3Input::planar(samples_.px, y_short, samples_.pz); }),
             "planar arrays have mismatched lengths: x 100, y 99, z 100");
}

// view() used to give every array px's length: a shorter py was read past its end.
TEST_F(MisuseHost, SampleBufferWithArraysOfDifferentLengthsIsRejected) {
  samples_.py.pop_back();
  EXPECT_HAS(message_of<InputError>([&] { samples_.view(); }),
             "SampleBuffer::py holds 99 values and px 100; every array needs one value per sample");
  samples_.py.push_back(0.0f);
  samples_.nz.push_back(0.0f);
  EXPECT_HAS(message_of<InputError>([&] { samples_.view(); }), "SampleBuffer::nz holds 101");
}

TEST_F(MisuseHost, MaskAndMaterialArraysOfTheWrongLengthAreRejected) {
  std::vector<std::uint8_t> mask(kN - 1, 1);
  Samples view = samples_.view();
  view.mask = mask.data();
  view.mask_count = mask.size();
  expect_rejected(view, rgb_out(), "mismatched lengths: positions 100, mask 99");
  view = samples_.view();
  view.material_count = kN + 1;
  expect_rejected(view, rgb_out(), "mismatched lengths: positions 100, material indices 101");
  std::vector<std::uint16_t> narrow(kN, 0);
  view = samples_.view();
  view.material_u16 = narrow.data();
  expect_rejected(view, rgb_out(), "give either 16-bit or 32-bit material indices, not both");
}

TEST_F(MisuseHost, DoubleOutputWithoutReferencePrecisionIsRejected) {
  std::vector<double> rgb_double(3 * kN, -7.0);
  Outputs out = rgb_out();
  out.rgb_double = rgb_double;
  expect_rejected(samples_.view(), out, "Outputs::rgb_double needs precision 'reference'");
  for (double v : rgb_double) ASSERT_EQ(v, -7.0);
}

// A NaN origin used to shade every sample as NaN, silently.
TEST_F(MisuseHost, NonFiniteOriginIsRejected) {
  ShadeOptions options;
  options.origin_mode = OriginMode::Given;
  options.origin = {1.0, 2.0, std::numeric_limits<double>::infinity()};
  expect_rejected(samples_.view(), rgb_out(),
                  "ShadeOptions::origin (1, 2, inf) is not finite; OriginMode::Given needs the "
                  "finite world point",
                  options);
}

// Values cast into the option enums used to pick an arbitrary program or none.
TEST_F(MisuseHost, OptionEnumeratorsOutOfRangeAreRejected) {
  ShadeOptions precision;
  precision.precision = static_cast<Precision>(7);
  expect_rejected(samples_.view(), rgb_out(),
                  "ShadeOptions::precision holds 7, which is none of its enumerators", precision);
  ShadeOptions shape;
  shape.shape = static_cast<KernelShape>(-1);
  expect_rejected(samples_.view(), rgb_out(), "ShadeOptions::shape holds -1", shape);
  ShadeOptions policy;
  policy.nonfinite = static_cast<NonFinitePolicy>(2);
  expect_rejected(samples_.view(), rgb_out(), "ShadeOptions::nonfinite holds 2", policy);
}

// --- image output ----------------------------------------------------------------------------

// A failed write used to name the internal temporary file ("<path>.tmp-<pid>-<hex>.png").
TEST(MisuseImageIo, FailedImageWriteNamesTheUsersPathAndNoTemporaryFile) {
  test::TempDir dir;
  std::ofstream(dir.file("a-file")) << "x";
  std::vector<float> rgb(3 * 4, 0.5f);
  GBuffer g;
  g.width = 2;
  g.height = 2;
  g.samples.resize(4);
  for (const std::string& target :
       {dir.file("missing/out.png"), dir.file("missing/out.exr"), dir.file("a-file/out.png")}) {
    const std::string m = message_of<InputError>([&] {
      write_image(target, 2, 2, {{"", rgb.data()}});
    });
    EXPECT_HAS(m, "cannot write '" + target + "'");
    EXPECT_EQ(m.find(".tmp-"), std::string::npos) << m;
  }
  const std::string target = dir.file("missing/g.exr");
  const std::string m = message_of<InputError>([&] { save_gbuffer_exr(target, g); });
  EXPECT_HAS(m, "cannot write G-buffer '" + target + "'");
  EXPECT_EQ(m.find(".tmp-"), std::string::npos) << m;
  EXPECT_HAS(m, "does not exist");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a-file"});
}

// The temporary is written in full and the rename then fails: the temporary must go with it.
TEST(MisuseImageIo, FailedRenameOverADirectoryLeavesNoTemporaryBehind) {
  test::TempDir dir;
  std::filesystem::create_directory(dir.file("out.png"));
  std::filesystem::create_directory(dir.file("g.exr"));
  std::vector<float> rgb(3 * 4, 0.5f);
  GBuffer g;
  g.width = 2;
  g.height = 2;
  g.samples.resize(4);
  const std::string m = message_of<InputError>([&] {
    write_image(dir.file("out.png"), 2, 2, {{"", rgb.data()}});
  });
  EXPECT_HAS(m, "cannot write '" + dir.file("out.png") + "': Is a directory");
  const std::string mg = message_of<InputError>([&] { save_gbuffer_exr(dir.file("g.exr"), g); });
  EXPECT_HAS(mg, "cannot write G-buffer '" + dir.file("g.exr") + "': Is a directory");
  std::vector<std::string> left = dir.entries();
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"g.exr", "out.png"}));
  EXPECT_TRUE(std::filesystem::is_empty(dir.file("out.png")));
  EXPECT_TRUE(std::filesystem::is_empty(dir.file("g.exr")));
}

// The temporary's name is the target's plus about 30 characters; for a target whose name is near
// NAME_MAX it used to exceed it, and the write failed though the target's name was valid.
TEST(MisuseImageIo, TargetWhoseNameIsNearTheFileNameLimitIsWritten) {
  test::TempDir dir;
  const std::string name = std::string(NAME_MAX - 4, 'a') + ".png";
  std::vector<float> rgb(3 * 4, 0.5f);
  write_image(dir.file(name), 2, 2, {{"", rgb.data()}});
  EXPECT_EQ(dir.entries(), std::vector<std::string>{name});
  EXPECT_GT(std::filesystem::file_size(dir.file(name)), 0u);
}

// OpenImageIO's own message names the file it was asked to open, the temporary; the error must
// name the caller's path instead, and an existing file at that path must keep its content.
// Permissions do not bind root, so this needs an ordinary user.
TEST(MisuseImageIo, WriteIntoAReadOnlyDirectoryNamesTheUsersPathAndKeepsTheOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  test::TempDir dir;
  const std::string locked = dir.file("locked");
  std::filesystem::create_directory(locked);
  std::ofstream(locked + "/out.png") << "old";
  std::filesystem::permissions(
      locked, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  std::vector<float> rgb(3 * 4, 0.5f);
  std::string messages[2];
  int k = 0;
  for (const char* file : {"/out.png", "/out.exr"}) {
    const std::string target = locked + file;
    messages[k] = message_of<InputError>([&] { write_image(target, 2, 2, {{"", rgb.data()}}); });
    EXPECT_HAS(messages[k], "cannot write '" + target + "'");
    EXPECT_EQ(messages[k].find(".tmp-"), std::string::npos) << messages[k];
    ++k;
  }
  std::filesystem::permissions(locked, std::filesystem::perms::owner_all);
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(locked))
    left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"out.png"});
  std::ifstream in(locked + "/out.png");
  std::string content;
  in >> content;
  EXPECT_EQ(content, "old");
}

}  // namespace
}  // namespace clshade
