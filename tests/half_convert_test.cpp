// Half storage's host conversions (host/lib/half_convert.cpp): the array functions, which use
// the CPU's F16C instructions where it has them, against cl_half.h's value-by-value conversion,
// which is what half storage meant before and what docs/NUMERICS.md describes. Exact equality of
// the bits: a half storage result must not depend on which CPU staged it.
#include "half_convert.hpp"

#include <CL/cl_half.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace clshade {
namespace {

float from_bits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// Converts `in` both ways and reports the first value whose bits differ. Lengths that are not a
// multiple of 8 take the array functions' tails too.
void expect_same_halves(const std::vector<float>& in) {
  std::vector<cl_half> got(in.size());
  floats_to_halves(in.data(), got.data(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const cl_half want = float_to_half_scalar(in[i]);
    if (got[i] != want) {
      std::uint32_t bits;
      std::memcpy(&bits, &in[i], sizeof bits);
      FAIL() << "float bits 0x" << std::hex << bits << ": array 0x" << got[i] << ", scalar 0x"
             << want;
    }
  }
}

TEST(HalfConvert, EveryHalfBecomesTheSameFloat) {
  std::vector<cl_half> all(65536 + 5);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<cl_half>(i);
  std::vector<float> got(all.size());
  halves_to_floats(all.data(), got.data(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const float want = cl_half_to_float(all[i]);
    std::uint32_t a, b;
    std::memcpy(&a, &got[i], sizeof a);
    std::memcpy(&b, &want, sizeof b);
    // NaN halves included: the payload must survive the same way.
    ASSERT_EQ(a, b) << "half 0x" << std::hex << all[i];
  }
}

TEST(HalfConvert, RoundingTiesAndTheirNeighboursMatchTheScalarConversion) {
  // For every pair of neighbouring finite halves, the float halfway between them (a tie, which
  // goes to the even one) and the floats one ulp either side: where a wrong rounding shows.
  std::vector<float> in;
  for (std::uint32_t h = 0; h < 0x7bff; ++h) {
    for (const float sign : {1.0f, -1.0f}) {
      const double a = cl_half_to_float(static_cast<cl_half>(h));
      const double b = cl_half_to_float(static_cast<cl_half>(h + 1));
      const float mid = static_cast<float>(sign * 0.5 * (a + b));  // exact: 11 bits + 1
      in.push_back(mid);
      in.push_back(std::nextafter(mid, 0.0f));
      in.push_back(std::nextafter(mid, sign * std::numeric_limits<float>::infinity()));
    }
  }
  expect_same_halves(in);
}

TEST(HalfConvert, SpreadOfAllFloatBitPatternsMatchesTheScalarConversion) {
  // One bit pattern in 251 across the whole 32-bit range: normal, subnormal, beyond the half's
  // range (saturated to 65504), infinities (saturated too) and NaNs (kept NaN, payload as the
  // scalar conversion keeps it).
  std::vector<float> in;
  for (std::uint64_t u = 0; u <= 0xffffffffull; u += 251)
    in.push_back(from_bits(static_cast<std::uint32_t>(u)));
  for (const std::uint32_t u :
       {0x7f800000u, 0xff800000u, 0x7fc00000u, 0xffc00001u, 0x7f800001u, 0x477fe000u, 0x477fefffu,
        0x477ff000u, 0x00000001u, 0x80000000u, 0x33000000u, 0x33000001u, 0x387fc000u})
    in.push_back(from_bits(u));
  in.push_back(1.0f);  // an odd count: the tail
  expect_same_halves(in);
}

TEST(HalfConvert, SaturatesInsteadOfOverflowing) {
  // The policy itself, independent of either implementation: the largest finite half.
  const std::vector<float> in = {1e6f,
                                 -1e6f,
                                 65520.0f,
                                 std::numeric_limits<float>::infinity(),
                                 -std::numeric_limits<float>::infinity(),
                                 65504.0f,
                                 3.0f,
                                 std::numeric_limits<float>::quiet_NaN(),
                                 0.0f};
  std::vector<cl_half> got(in.size());
  floats_to_halves(in.data(), got.data(), in.size());
  EXPECT_EQ(got[0], 0x7bff);
  EXPECT_EQ(got[1], 0xfbff);
  EXPECT_EQ(got[2], 0x7bff);  // would round to infinity without the clamp
  EXPECT_EQ(got[3], 0x7bff);
  EXPECT_EQ(got[4], 0xfbff);
  EXPECT_EQ(got[5], 0x7bff);
  EXPECT_EQ(got[6], 0x4200);
  EXPECT_EQ(got[7] & 0x7c00, 0x7c00);  // NaN stays NaN
  EXPECT_NE(got[7] & 0x03ff, 0);
  EXPECT_EQ(got[8], 0);
}

}  // namespace
}  // namespace clshade
