// The kernels' own transcendental approximations (kernels/math_precise.cl, math_fast.cl), each
// measured over its whole input range against double precision on the host. The functions are
// the ones compiled into the shading program: the test appends its kernels to that source.
#include <CL/cl.h>
#include <CL/cl_half.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"
#include "clshade/opencl_interop.hpp"
#include "power_fit.hpp"
#include "program_cache.hpp"

namespace clshade {
namespace {

// Calls one function of the vector shape (16 lanes) over float inputs.
const char* kTestKernels = R"CLC(
__kernel void test_log2(__global const float* x, __global float* y) {
  const size_t i = get_global_id(0);
  vstore16(clshade_log2(vload16(i, x)), i, y);
}
__kernel void test_exp2(__global const float* x, __global float* y) {
  const size_t i = get_global_id(0);
  vstore16(clshade_exp2(vload16(i, x)), i, y);
}
__kernel void test_rsqrt(__global const float* x, __global float* y) {
  const size_t i = get_global_id(0);
  vstore16(clshade_rsqrt(vload16(i, x)), i, y);
}
__kernel void test_rsqrt_nr(__global const float* x, __global float* y) {
  const size_t i = get_global_id(0);
  vstore16(clshade_rsqrt_nr(vload16(i, x)), i, y);
}
__kernel void test_recip_att(__global const float* x, __global float* y) {
  const size_t i = get_global_id(0);
  vstore16(clshade_recip_att(vload16(i, x)), i, y);
}
#ifdef CLSHADE_HALF_STORAGE
__kernel void test_half_to_float(__global const ushort* h, __global float* y) {
  const size_t i = get_global_id(0);
  vstore16(clshade_half_to_float(vload16(i, h)), i, y);
}
__kernel void test_float_to_half(__global const float* x, __global ushort* h) {
  const size_t i = get_global_id(0);
  vstore16(clshade_float_to_half(vload16(i, x)), i, h);
}
#endif
__kernel void test_pow01(__global const float* x, __global const float* p, __global float* y) {
  const size_t i = get_global_id(0);
  vstore16(clshade_pow01(vload16(i, x), vload16(i, p)), i, y);
}
/* c: the integer part of the exponent, then the fit's c1 .. c5 */
__kernel void test_pow_split(__global const float* x, __global const float* c, __global float* y) {
  const size_t i = get_global_id(0);
  float fit[CLSHADE_POW_FIT_TERMS];
  for (int k = 0; k < CLSHADE_POW_FIT_TERMS; ++k) fit[k] = c[1 + k];
  vstore16(pow_split(vload16(i, x), (uint)c[0], fit), i, y);
}
)CLC";

struct Errors {
  double max_rel = 0, max_abs = 0, at = 0;
};

class KernelMath : public testing::TestWithParam<Precision> {
 protected:
  static Context& context() {
    static Context ctx("cpu");
    return ctx;
  }

  // Runs `name` over `x` (and `p` for pow01), 16 lanes per work-item; `in_bytes` and
  // `out_bytes` are the element sizes (2 for half bit patterns).
  std::vector<float> run(const char* name, std::vector<float> x, std::vector<float> p = {}) {
    return run_raw(name, x, p);
  }

  template <typename In, typename Out = float>
  std::vector<Out> run_raw(const char* name, std::vector<In> x, std::vector<float> p = {}) {
    const std::size_t n = x.size();
    const std::size_t padded = (n + 15) / 16 * 16;
    x.resize(padded, x.empty() ? In(1) : x.back());
    if (!p.empty()) p.resize(padded, p.back());
    cl_context ctx = opencl_context(context());
    cl_command_queue q = opencl_queue(context());
    cl_device_id dev;
    clGetCommandQueueInfo(q, CL_QUEUE_DEVICE, sizeof(dev), &dev, nullptr);
    std::string src = kernel_source("shade.cl") + kTestKernels;
    const char* text = src.c_str();
    cl_int err;
    cl_program prog = clCreateProgramWithSource(ctx, 1, &text, nullptr, &err);
    std::string opts =
        "-w -cl-std=CL1.2 -cl-denorms-are-zero -DCLSHADE_HALF_STORAGE -DCLSHADE_LANES=16 "
        "-DCLSHADE_PRECISION=" +
        std::to_string(static_cast<int>(GetParam()));
    err = clBuildProgram(prog, 1, &dev, opts.c_str(), nullptr, nullptr);
    if (err != CL_SUCCESS) {
      std::size_t len = 0;
      clGetProgramBuildInfo(prog, dev, CL_PROGRAM_BUILD_LOG, 0, nullptr, &len);
      std::string log(len, '\0');
      clGetProgramBuildInfo(prog, dev, CL_PROGRAM_BUILD_LOG, len, log.data(), nullptr);
      ADD_FAILURE() << "build failed:\n" << log;
    }
    cl_kernel k = clCreateKernel(prog, name, &err);
    EXPECT_EQ(err, CL_SUCCESS) << name;
    cl_mem bx = clCreateBuffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, padded * sizeof(In),
                               x.data(), &err);
    cl_mem bp = p.empty() ? nullptr
                          : clCreateBuffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, padded * 4,
                                           p.data(), &err);
    cl_mem by = clCreateBuffer(ctx, CL_MEM_WRITE_ONLY, padded * sizeof(Out), nullptr, &err);
    cl_uint a = 0;
    clSetKernelArg(k, a++, sizeof(cl_mem), &bx);
    if (bp) clSetKernelArg(k, a++, sizeof(cl_mem), &bp);
    clSetKernelArg(k, a++, sizeof(cl_mem), &by);
    std::size_t global = padded / 16;
    EXPECT_EQ(clEnqueueNDRangeKernel(q, k, 1, nullptr, &global, nullptr, 0, nullptr, nullptr),
              CL_SUCCESS);
    std::vector<Out> y(padded);
    clEnqueueReadBuffer(q, by, CL_TRUE, 0, padded * sizeof(Out), y.data(), 0, nullptr, nullptr);
    clReleaseMemObject(bx);
    if (bp) clReleaseMemObject(bp);
    clReleaseMemObject(by);
    clReleaseKernel(k);
    clReleaseProgram(prog);
    y.resize(n);
    return y;
  }

  bool fast() const { return GetParam() == Precision::Fast; }
};

// Every 64th float from FLT_MIN to 1 (all exponents, 16M values), plus a few above 1.
std::vector<float> log2_inputs() {
  std::vector<float> x;
  std::uint32_t lo, hi;
  float fmin = std::numeric_limits<float>::min(), one = 1.0f;
  std::memcpy(&lo, &fmin, 4);
  std::memcpy(&hi, &one, 4);
  for (std::uint32_t b = lo; b <= hi; b += 64) {
    float v;
    std::memcpy(&v, &b, 4);
    x.push_back(v);
  }
  for (float v : {1.0f, 1.0000001f, 1.5f, 2.0f, 1e10f}) x.push_back(v);
  return x;
}

TEST_P(KernelMath, Log2RelativeErrorOverAllNormalFloatsUpToOne) {
  std::vector<float> x = log2_inputs();
  std::vector<float> y = run("test_log2", x);
  Errors e;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double want = std::log2(static_cast<double>(x[i]));
    if (want == 0) {
      ASSERT_EQ(y[i], 0.0f) << "log2(1) must be exactly 0";
      continue;
    }
    const double rel = std::abs(y[i] - want) / std::abs(want);
    if (rel > e.max_rel) e = {rel, 0, x[i]};
  }
  // What a power needs is the relative error of log2 x: it becomes the relative error of
  // p log2 x. precise: a few ulp (series truncation is below 1e-9); fast: the fitted
  // polynomial's 5.8e-5 plus rounding.
  const double bound = fast() ? 6.5e-5 : 4 * std::ldexp(1.0, -23);
  EXPECT_LE(e.max_rel, bound) << "worst at x = " << e.at;
  RecordProperty("max_rel_err", std::to_string(e.max_rel));
  std::printf("log2 (%s): max relative error %.3g at x = %.9g\n", to_string(GetParam()), e.max_rel,
              e.at);
}

TEST_P(KernelMath, Exp2RelativeErrorOverTheNonPositiveRange) {
  std::vector<float> y_in;
  for (int i = 0; i <= 4000000; ++i) y_in.push_back(-126.0f * static_cast<float>(i) / 4000000.0f);
  for (int k = 0; k <= 126; ++k) y_in.push_back(-static_cast<float>(k));
  for (float v : {-126.5f, -127.0f, -150.0f, -1e30f, -std::numeric_limits<float>::infinity()})
    y_in.push_back(v);
  std::vector<float> r = run("test_exp2", y_in);
  Errors e;
  for (std::size_t i = 0; i < y_in.size(); ++i) {
    if (y_in[i] < -126.0f) {
      EXPECT_EQ(r[i], 0.0f) << "2^" << y_in[i] << " flushes to 0";
      continue;
    }
    const double want = std::exp2(static_cast<double>(y_in[i]));
    const double rel = std::abs(r[i] - want) / want;
    if (rel > e.max_rel) e = {rel, 0, y_in[i]};
  }
  // precise: the series to f^7 truncates below 5e-9, so rounding dominates (a few ulp);
  // fast: the series to f^4 truncates at (ln2 / 2)^5 / 5! = 4.2e-5 at |f| = 1/2, plus the
  // higher terms and rounding (5.6e-5 measured).
  const double bound = fast() ? 6e-5 : 4 * std::ldexp(1.0, -23);
  EXPECT_LE(e.max_rel, bound) << "worst at y = " << e.at;
  std::printf("exp2 (%s): max relative error %.3g at y = %.9g\n", to_string(GetParam()), e.max_rel,
              e.at);
}

TEST_P(KernelMath, Pow01RelativeErrorWhereTheResultMatters) {
  std::vector<float> x, p;
  const float exponents[] = {0.0f,  0.25f,  0.5f,    1.0f, 2.5f, 8.0f,
                             31.5f, 100.3f, 1000.7f, 1e4f, 1e5f, 1e6f};
  for (float e : exponents) {
    for (int i = 0; i <= 20000; ++i) {
      // Log-spaced bases in [1e-6, 1], denser near 1 where large exponents live.
      const double t = static_cast<double>(i) / 20000.0;
      x.push_back(static_cast<float>(std::pow(10.0, -6.0 * t * t)));
      p.push_back(e);
    }
    x.push_back(0.0f);
    p.push_back(e);
    x.push_back(1.0f);
    p.push_back(e);
  }
  std::vector<float> r = run("test_pow01", x, p);
  Errors e;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (p[i] == 0.0f) {
      ASSERT_EQ(r[i], 1.0f) << "x^0 = 1, including 0^0";
      continue;
    }
    if (x[i] == 0.0f) {
      ASSERT_EQ(r[i], 0.0f) << "0^p = 0 for p > 0";
      continue;
    }
    const double want = std::pow(static_cast<double>(x[i]), static_cast<double>(p[i]));
    ASSERT_TRUE(std::isfinite(r[i]));
    ASSERT_LE(r[i], 1.0f) << "x^p never exceeds 1 for x <= 1";
    // Below 2^-20 a power is far under every output bound's absolute floor; there only the
    // absolute error matters.
    if (want < std::ldexp(1.0, -20)) {
      ASSERT_LE(std::abs(r[i] - want), std::ldexp(1.0, -20)) << x[i] << "^" << p[i];
      continue;
    }
    const double rel = std::abs(r[i] - want) / want;
    if (rel > e.max_rel) e = {rel, p[i], x[i]};
  }
  // |p log2 x| <= 20 where the result is above 2^-20, so the relative error is at most
  // 20 ln2 times log2's relative error plus exp2's: precise 20 * 0.69 * 4.8e-7 + 4.8e-7 < 8e-6,
  // fast 20 * 0.69 * 6.5e-5 + 6e-5 < 1e-3.
  const double bound = fast() ? 1e-3 : 8e-6;
  EXPECT_LE(e.max_rel, bound) << "worst at x = " << e.at << ", p = " << e.max_abs;
  std::printf("pow01 (%s): max relative error %.3g at x = %.9g, p = %g\n", to_string(GetParam()),
              e.max_rel, e.at, e.max_abs);
}

// The power of a non-integer shininess by x^n squarings times the host's fit of x^f, a
// polynomial of degree 3 to 5 (host/lib/power_fit.hpp): fast takes it from p of about 11 up to
// 512, precise from about 20, where the fit is more accurate than precise's own exp2(p log2 x).
// Each mode's kernels take only its own fits, so each test runs in one mode (FastPower and
// PrecisePower below). The test kernel evaluates all five terms, as the generic kernel does.
class SplitPower : public KernelMath {
 protected:
  PowerFit fit(float p) const { return fast() ? fast_power_fit(p) : precise_power_fit(p); }
  // What the host allows the fit beyond the squarings (their error is in the bound below).
  double fit_budget() const {
    return fast() ? kPowerFitMaxRelativeError : kPrecisePowerFitMaxRelativeError;
  }

  void expect_no_fit(std::initializer_list<float> exponents) const {
    for (float p : exponents) {
      const PowerFit c = fit(p);
      for (std::size_t k = 0; k < c.size(); ++k)
        EXPECT_EQ(c[k], 0.0f) << "p = " << p << ", c" << k + 1;
    }
  }

  // The kernel's x^n q(x) against x^p in double, at 200001 log-spaced x in [1e-6, 1] and at 0
  // and 1; the worst relative error over the exponents, where x^p >= 2^-20.
  void expect_split_power_within_its_budget(std::initializer_list<float> exponents) {
    double worst = 0, worst_p = 0;
    for (float p : exponents) {
      const PowerFit c = fit(p);
      ASSERT_GT(c[0], 0.0f) << "p = " << p;
      const unsigned n = static_cast<unsigned>(std::floor(p));
      std::vector<float> x;
      for (int i = 0; i <= 200000; ++i) {
        const double t = static_cast<double>(i) / 200000.0;  // log-spaced in [1e-6, 1]
        x.push_back(static_cast<float>(std::pow(10.0, -6.0 * t * t)));
      }
      x.push_back(0.0f);
      x.push_back(1.0f);
      std::vector<float> args = {static_cast<float>(n)};
      args.insert(args.end(), c.begin(), c.end());
      const std::vector<float> r = run("test_pow_split", x, args);
      // The fit's budget (measured by the host on a grid, in the same float arithmetic, q's
      // roundings included), plus the squarings: x^(2^k) by k squarings carries about 2^k
      // roundings of 2^-24, and the product of at most nine of them at most n + 9, and the
      // product with q one more.
      const double bound = fit_budget() + (n + 16) * std::ldexp(1.0, -24);
      double max_rel = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        ASSERT_TRUE(r[i] >= 0.0f && r[i] <= 1.0f) << x[i] << "^" << p << " = " << r[i];
        if (x[i] == 0.0f) {
          ASSERT_EQ(r[i], 0.0f) << "0^p = 0";
          continue;
        }
        if (x[i] == 1.0f) {
          ASSERT_EQ(r[i], 1.0f) << "1^p = 1: the highlight's peak is exact";
          continue;
        }
        const double want = std::pow(static_cast<double>(x[i]), static_cast<double>(p));
        if (want < std::ldexp(1.0, -20)) {
          ASSERT_LE(std::abs(r[i] - want), std::ldexp(1.0, -20)) << x[i] << "^" << p;
          continue;
        }
        max_rel = std::max(max_rel, std::abs(r[i] - want) / want);
      }
      EXPECT_LE(max_rel, bound) << "p = " << p;
      std::printf("  p = %g, degree %u: max relative error %.3g\n", p, power_fit_degree(c),
                  max_rel);
      if (max_rel > worst) worst = max_rel, worst_p = p;
    }
    std::printf("pow_split (%s): max relative error %.3g at p = %g\n", to_string(GetParam()), worst,
                worst_p);
  }

  // The degree the host chose at each exponent: the lowest that meets the mode's budget, since
  // each degree costs a multiply-add per light.
  void expect_degrees(std::initializer_list<std::pair<float, unsigned>> expected) const {
    for (const auto& [p, degree] : expected)
      EXPECT_EQ(power_fit_degree(fit(p)), degree) << "p = " << p;
  }
};

// Neither mode fits these: integers (exact repeated squaring), exponents from 512 on (the
// integer part has more bits than the squaring loop), ones too small for a polynomial of
// degree 5 to reach either budget, and invalid ones.
const std::initializer_list<float> kNeverFitted = {0.0f,
                                                   1.0f,
                                                   32.0f,
                                                   256.0f,
                                                   0.25f,
                                                   1.5f,
                                                   8.5f,
                                                   10.5f,
                                                   512.5f,
                                                   1000.7f,
                                                   1e6f,
                                                   -3.5f,
                                                   std::numeric_limits<float>::quiet_NaN(),
                                                   std::numeric_limits<float>::infinity()};

class FastPower : public SplitPower {};

TEST_P(FastPower, FitIsMadeOnlyWhereItBeatsTheOtherPaths) {
  expect_no_fit(kNeverFitted);
  for (float p : {11.5f, 16.5f, 20.5f, 22.5f, 24.25f, 31.5f, 40.7f, 63.9f, 100.3f, 255.5f, 511.9f})
    EXPECT_GT(fit(p)[0], 0.0f) << "p = " << p << " should be fitted";
}

TEST_P(FastPower, FitTakesTheLowestDegreeThatMeetsTheBudget) {
  // Against fast's 2^-12 = 2.4e-4. A separate float emulation of the interpolation (numpy)
  // gave: at p = 11.5 cubic 3.3e-3, quartic 6.8e-4, degree 5 1.5e-4; at 16.5 cubic 7.3e-4,
  // quartic 1.1e-4; at 20.5 cubic 3.0e-4, quartic 3.5e-5; at 22.5 cubic 2.0e-4.
  expect_degrees({{11.5f, 5u}, {16.5f, 4u}, {20.5f, 4u}, {22.5f, 3u}, {31.5f, 3u}, {100.3f, 3u}});
}

TEST_P(FastPower, SplitPowerRelativeErrorWhereTheResultMatters) {
  expect_split_power_within_its_budget(
      {11.5f, 16.5f, 20.5f, 22.5f, 24.25f, 31.5f, 40.7f, 63.9f, 100.3f, 255.5f, 511.9f});
}

INSTANTIATE_TEST_SUITE_P(FastMode, FastPower, testing::Values(Precision::Fast),
                         [](const testing::TestParamInfo<Precision>& info) {
                           return to_string(info.param);
                         });

class PrecisePower : public SplitPower {};

TEST_P(PrecisePower, FitIsMadeOnlyWhereItIsMoreAccurateThanExp2AndLog2) {
  // As fast's, and also not below about 20, where degree 5 misses precise's 2^-17.
  expect_no_fit(kNeverFitted);
  expect_no_fit({11.5f, 15.5f, 16.5f});
  for (float p : {20.5f, 22.5f, 24.25f, 31.5f, 40.7f, 50.5f, 63.9f, 100.3f, 255.5f, 511.9f})
    EXPECT_GT(fit(p)[0], 0.0f) << "p = " << p << " should be fitted";
}

TEST_P(PrecisePower, FitTakesTheLowestDegreeThatMeetsTheBudget) {
  // Against 2^-17 plus the squarings' (n + 16) 2^-24, about 1e-5. The same emulation: at
  // p = 20.5 quartic 3.5e-5, degree 5 5.1e-6; at 22.5 quartic 2.2e-5, degree 5 3.2e-6; at 31.5
  // cubic 5.1e-5, quartic 4.8e-6 (the bench scene's exponent); at 40.7 cubic 1.4e-5, quartic
  // 2.5e-6; at 50.5 cubic 8.9e-6.
  expect_degrees({{20.5f, 5u}, {22.5f, 5u}, {31.5f, 4u}, {40.7f, 4u}, {50.5f, 3u}, {100.3f, 3u}});
}

TEST_P(PrecisePower, SplitPowerRelativeErrorWhereTheResultMatters) {
  expect_split_power_within_its_budget(
      {20.5f, 22.5f, 24.25f, 31.5f, 40.7f, 50.5f, 63.9f, 100.3f, 255.5f, 511.9f});
}

INSTANTIATE_TEST_SUITE_P(PreciseMode, PrecisePower, testing::Values(Precision::Precise),
                         [](const testing::TestParamInfo<Precision>& info) {
                           return to_string(info.param);
                         });

std::vector<float> log_spaced(double lo_exp, double hi_exp, int count) {
  std::vector<float> x;
  for (int i = 0; i <= count; ++i)
    x.push_back(static_cast<float>(std::pow(10.0, lo_exp + (hi_exp - lo_exp) * i / count)));
  return x;
}

Errors relative_errors(const std::vector<float>& x, const std::vector<float>& r,
                       double (*want)(double)) {
  Errors e;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = want(static_cast<double>(x[i]));
    const double rel = std::abs(r[i] - w) / w;
    if (!(rel <= e.max_rel)) e = {rel, 0, x[i]};
  }
  return e;
}

double exact_rsqrt(double x) { return 1.0 / std::sqrt(x); }
double exact_recip(double x) { return 1.0 / x; }

// The accurate reciprocal square root, which normalises each sample's normal and eye
// direction in both modes: the built-in, which OpenCL allows 2 ulp.
TEST_P(KernelMath, RsqrtRelativeErrorAcrossTheFloatRange) {
  const std::vector<float> x = log_spaced(-36.0, 36.0, 2000000);
  const Errors e = relative_errors(x, run("test_rsqrt", x), exact_rsqrt);
  EXPECT_LE(e.max_rel, 2 * std::ldexp(1.0, -23)) << "worst at x = " << e.at;
  std::printf("rsqrt (%s): max relative error %.3g at x = %.9g\n", to_string(GetParam()), e.max_rel,
              e.at);
}

// The per-light reciprocal square root (the light direction), in both modes: where the device
// has a 12-bit estimate (x86), one Newton step makes its relative error e into 1.5 e^2 with
// e <= 1.5 * 2^-12, that is 2.0e-7, plus the step's own three roundings (3 * 2^-24); elsewhere
// the built-in's 2 ulp.
TEST_P(KernelMath, LightRsqrtRelativeErrorAcrossTheFloatRange) {
  const std::vector<float> x = log_spaced(-36.0, 36.0, 2000000);
  const Errors e = relative_errors(x, run("test_rsqrt_nr", x), exact_rsqrt);
  EXPECT_LE(e.max_rel, 1.5 * std::ldexp(1.5, -12) * std::ldexp(1.5, -12) + 3 * std::ldexp(1.0, -24))
      << "worst at x = " << e.at;
  std::printf("rsqrt_nr (%s): max relative error %.3g at x = %.9g\n", to_string(GetParam()),
              e.max_rel, e.at);
}

// The per-light reciprocal (the attenuation). Where the device has a 12-bit estimate (x86):
// precise refines it by one Newton step, e^2 with e <= 1.5 * 2^-12 plus two roundings; fast
// takes it bare, e itself, which scales a light's terms and so stays within fast's 1e-3.
// Elsewhere a division in both modes.
TEST_P(KernelMath, LightRecipRelativeErrorAcrossTheFloatRange) {
  const std::vector<float> x = log_spaced(-37.0, 37.0, 2000000);
  const Errors e = relative_errors(x, run("test_recip_att", x), exact_recip);
  const double est = std::ldexp(1.5, -12);
  const double bound = fast() ? est : est * est + 2 * std::ldexp(1.0, -24);
  EXPECT_LE(e.max_rel, bound) << "worst at x = " << e.at;
  std::printf("recip_att (%s): max relative error %.3g at x = %.9g\n", to_string(GetParam()),
              e.max_rel, e.at);
}

TEST_P(KernelMath, HalfToFloatIsExactForEveryHalf) {
  std::vector<std::uint16_t> h(65536);
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = static_cast<std::uint16_t>(i);
  std::vector<float> y = run_raw<std::uint16_t, float>("test_half_to_float", h);
  for (std::size_t i = 0; i < h.size(); ++i) {
    const float want = cl_half_to_float(h[i]);
    if (std::isnan(want)) {
      ASSERT_TRUE(std::isnan(y[i])) << "half 0x" << std::hex << i;
      continue;
    }
    ASSERT_EQ(y[i], want) << "half 0x" << std::hex << i;
  }
}

TEST_P(KernelMath, FloatToHalfRoundsToNearestEvenAndSaturates) {
  // Every half's neighbourhood: the value, halfway points to both neighbours and just off them,
  // plus values beyond the half range.
  std::vector<float> x;
  for (std::uint32_t i = 0; i < 0x7c00; ++i) {
    const float v = cl_half_to_float(static_cast<std::uint16_t>(i));
    const float next = cl_half_to_float(static_cast<std::uint16_t>(i + 1));
    const float mid = 0.5f * (v + next);
    for (float c : {v, mid, std::nextafter(mid, 0.0f), std::nextafter(mid, 1e9f)}) {
      x.push_back(c);
      x.push_back(-c);
    }
  }
  for (float v :
       {65504.0f, 65519.0f, 65520.0f, 1e6f, 3e38f, std::numeric_limits<float>::infinity()}) {
    x.push_back(v);
    x.push_back(-v);
  }
  std::vector<std::uint16_t> h = run_raw<float, std::uint16_t>("test_float_to_half", x);
  for (std::size_t i = 0; i < x.size(); ++i) {
    // The host's round-to-nearest-even conversion after the same saturation.
    const float sat = std::min(std::max(x[i], -65504.0f), 65504.0f);
    const std::uint16_t want = cl_half_from_float(sat, CL_HALF_RTE);
    ASSERT_EQ(h[i], want) << "x = " << x[i];
  }
}

INSTANTIATE_TEST_SUITE_P(FloatModes, KernelMath,
                         testing::Values(Precision::Precise, Precision::Fast),
                         [](const testing::TestParamInfo<Precision>& info) {
                           return to_string(info.param);
                         });

}  // namespace
}  // namespace clshade
