#include "accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "clshade/image_io.hpp"

namespace clshade::bench {
namespace {

float from_bits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

std::uint32_t to_bits(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

}  // namespace

AccuracyChecker::AccuracyChecker(const double* reference, std::size_t values)
    : reference_(reference), values_(values) {
  // Encoding every value with srgb_encode_8bit (a pow each) would cost more than the shading
  // being measured. It is monotonic, so its 255 thresholds, found by bisection over the bit
  // patterns of the floats in [0, 1], encode exactly the same with a binary search.
  thresholds_.resize(255);
  for (int k = 1; k <= 255; ++k) {
    std::uint32_t lo = 0, hi = to_bits(1.0f);  // encode(lo) < k <= encode(hi)
    while (hi - lo > 1) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      (srgb_encode_8bit(from_bits(mid)) >= k ? hi : lo) = mid;
    }
    thresholds_[k - 1] = from_bits(hi);
  }
  for (int i = 0; i <= 4096; ++i) {
    const float x = static_cast<float>(i) / 4096.0f;
    if (code(x) != srgb_encode_8bit(x))
      throw std::logic_error("8-bit code table disagrees with srgb_encode_8bit at " +
                             std::to_string(x));
  }
  reference_codes_.resize(values);
  for (std::size_t i = 0; i < values; ++i) reference_codes_[i] = code(reference[i]);
}

int AccuracyChecker::code(double linear) const {
  const float x = static_cast<float>(linear);
  if (!(x > 0.0f)) return 0;  // NaN too, as srgb_encode_8bit does
  return static_cast<int>(std::upper_bound(thresholds_.begin(), thresholds_.end(), x) -
                          thresholds_.begin());
}

Accuracy AccuracyChecker::compare(const float* out, std::size_t values) const {
  return compare_impl(out, values);
}

Accuracy AccuracyChecker::compare(const double* out, std::size_t values) const {
  return compare_impl(out, values);
}

template <typename T>
Accuracy AccuracyChecker::compare_impl(const T* out, std::size_t values) const {
  if (values > values_) throw std::logic_error("more outputs than reference values");
  Accuracy a;
  a.values = values;
  std::vector<float> abs_err(values);
  for (std::size_t i = 0; i < values; ++i) {
    const double o = static_cast<double>(out[i]);
    const double r = reference_[i];
    if (!std::isfinite(o)) {
      ++a.nonfinite;
      abs_err[i] = INFINITY;
      a.max_8bit_diff = std::max(a.max_8bit_diff, std::abs(code(o) - reference_codes_[i]));
      continue;
    }
    const double e = std::fabs(o - r);
    abs_err[i] = static_cast<float>(e);
    a.max_abs = std::max(a.max_abs, e);
    a.max_rel = std::max(a.max_rel, e / std::max(std::fabs(r), kRelativeFloor));
    a.max_8bit_diff = std::max(a.max_8bit_diff, std::abs(code(o) - reference_codes_[i]));
  }
  if (values > 0) {
    const std::size_t k = static_cast<std::size_t>(0.999 * static_cast<double>(values - 1));
    std::nth_element(abs_err.begin(), abs_err.begin() + k, abs_err.end());
    a.p999_abs = abs_err[k];
  }
  return a;
}

}  // namespace clshade::bench
