// Accuracy against the double-precision reference, value by value over every rgb channel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace clshade::bench {

// Relative errors use |out - ref| / max(|ref|, kRelativeFloor): below the floor a value is
// darker than an 8-bit sRGB code can tell apart from black, so its relative error means nothing.
inline constexpr double kRelativeFloor = 1e-3;

struct Accuracy {
  std::size_t values = 0;     // rgb channel values compared (3 per sample)
  double max_abs = 0.0;       // over the finite values
  double max_rel = 0.0;       // over the finite values, with kRelativeFloor
  double p999_abs = 0.0;      // 99.9th percentile of |out - ref| (non-finite values count high)
  int max_8bit_diff = 0;      // after clamping to [0, 1] and sRGB-encoding both to 8 bits
  std::size_t nonfinite = 0;  // NaN or infinite output values
};

class AccuracyChecker {
 public:
  // `reference` holds `values` doubles (3 per sample); it must outlive the checker.
  AccuracyChecker(const double* reference, std::size_t values);

  // Compares the first `values` outputs with the reference's first `values` values.
  Accuracy compare(const float* out, std::size_t values) const;
  Accuracy compare(const double* out, std::size_t values) const;

 private:
  template <typename T>
  Accuracy compare_impl(const T* out, std::size_t values) const;
  int code(double linear) const;

  const double* reference_;
  std::size_t values_;
  std::vector<std::uint8_t> reference_codes_;
  // thresholds_[k - 1] is the smallest float that clshade::srgb_encode_8bit maps to k or more.
  std::vector<float> thresholds_;
};

}  // namespace clshade::bench
