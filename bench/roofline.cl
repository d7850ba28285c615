/* Micro-kernels that measure the device's ceilings, for the roofline bound of each kernel.
 * FMA rate: every work-item runs ROOFLINE_CHAINS independent FMA chains in the widest vector
 * type, so neither FMA latency nor a lack of work-items hides the throughput. The chains
 * converge to c / (1 - b) and stay normal numbers; the sum written at the end keeps the
 * compiler from dropping any lane. Streaming bandwidth: a float4 copy of arrays far larger than
 * any cache. */
#ifdef ROOFLINE_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

#define CHAIN_STEP(a) a = fma(a, bv, cv)
#define CHAINS_16(STEP) \
  STEP(a0);             \
  STEP(a1);             \
  STEP(a2);             \
  STEP(a3);             \
  STEP(a4);             \
  STEP(a5);             \
  STEP(a6);             \
  STEP(a7);             \
  STEP(a8);             \
  STEP(a9);             \
  STEP(a10);            \
  STEP(a11);            \
  STEP(a12);            \
  STEP(a13);            \
  STEP(a14);            \
  STEP(a15)

#define DEFINE_FMA_KERNEL(NAME, REAL, REALV)                                                  \
  __kernel void NAME(__global REALV* out, const int iterations, const REAL b, const REAL c) { \
    const REALV bv = (REALV)(b), cv = (REALV)(c);                                             \
    const REALV base = (REALV)((REAL)get_global_id(0) * (REAL)1e-7);                          \
    REALV a0 = base, a1 = base + (REAL)0.01, a2 = base + (REAL)0.02, a3 = base + (REAL)0.03;  \
    REALV a4 = base + (REAL)0.04, a5 = base + (REAL)0.05, a6 = base + (REAL)0.06;             \
    REALV a7 = base + (REAL)0.07, a8 = base + (REAL)0.08, a9 = base + (REAL)0.09;             \
    REALV a10 = base + (REAL)0.10, a11 = base + (REAL)0.11, a12 = base + (REAL)0.12;          \
    REALV a13 = base + (REAL)0.13, a14 = base + (REAL)0.14, a15 = base + (REAL)0.15;          \
    for (int i = 0; i < iterations; ++i) {                                                    \
      CHAINS_16(CHAIN_STEP);                                                                  \
    }                                                                                         \
    const REALV s = ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7)) +                       \
                    ((a8 + a9) + (a10 + a11)) + ((a12 + a13) + (a14 + a15));                  \
    out[get_global_id(0)] = s;                                                                \
  }

/* Must match kRooflineChains and the lane counts in roofline.cpp. */
#ifdef ROOFLINE_FP64
DEFINE_FMA_KERNEL(fma_double8, double, double8)
#else
DEFINE_FMA_KERNEL(fma_float16, float, float16)
#endif

__kernel void stream_copy_float4(__global const float4* restrict in,
                                 __global float4* restrict out) {
  const size_t i = get_global_id(0);
  out[i] = in[i];
}
