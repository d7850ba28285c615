/* Conversions for half storage (CLSHADE_HALF_STORAGE), for the lanes of one work-item.
 * Written with integer vector operations: PoCL 3.1's vload_half / vstore_half convert one lane
 * at a time, which made half storage slower than float32 on CPUs. Halves travel as ushort bit
 * patterns, so no cl_khr_fp16 is needed. tests/math_test.cpp checks both directions against
 * the host's conversion for every one of the 65536 half values. */

/* Exact: every half is a float. Subnormal halves are scaled from their integer mantissa. */
CLSHADE_INLINE realv clshade_half_to_float(const ushortv h16) {
  const uintv h = CONVERT_UINTV(h16);
  const uintv sign = (h & 0x8000u) << 16;
  const uintv mag = h & 0x7fffu;
  /* Normal: move the exponent and mantissa into place and rebias the exponent by 127 - 15. */
  uintv bits = (mag << 13) + 0x38000000u;
  /* Infinity and NaN: the exponent must become all ones. */
  bits = (mag >= 0x7c00u) ? bits + 0x38000000u : bits;
  const realv sub = CONVERT_REALV(mag) * 5.9604645e-8f; /* mantissa * 2^-24 */
  const realv value = (mag < 0x0400u) ? sub : AS_REALV(bits);
  return AS_REALV(AS_UINTV(value) | sign);
}

/* Round to nearest even, saturating at the largest half (65504) instead of overflowing to
 * infinity; NaN, which valid input never produces, also becomes 65504. */
CLSHADE_INLINE ushortv clshade_float_to_half(const realv x) {
  const uintv sign = (AS_UINTV(x) >> 16) & 0x8000u;
  const realv a = fmin(fabs(x), 65504.0f);
  const uintv f = AS_UINTV(a);
  /* Subnormal halves (below 2^-14): adding 0.5 makes the float unit round the mantissa to a
   * multiple of 2^-24; the low bits of the sum are then the half's bits. */
  const uintv sub = AS_UINTV(a + 0.5f) - 0x3f000000u;
  /* Normal halves: rebias the exponent, round the 13 dropped bits to nearest even. */
  const uintv odd = (f >> 13) & 1u;
  const uintv normal = (f - 0x38000000u + 0x0fffu + odd) >> 13;
  const uintv h = (f < 0x38800000u) ? sub : normal;
  return CONVERT_USHORTV(h | sign);
}
