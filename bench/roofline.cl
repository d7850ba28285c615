/* Micro-kernels that measure the device's ceilings, for the roofline bound of each kernel.
 * FMA rate: every work-item runs ROOFLINE_CHAINS independent FMA chains of the device's native
 * vector type, so neither FMA latency nor a lack of work-items hides the throughput. The chains
 * converge to c / (1 - b) and stay normal numbers; the sum written at the end keeps the
 * compiler from dropping any lane. Streaming bandwidth: a float4 copy of arrays far larger than
 * any cache. */
#ifdef ROOFLINE_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#ifndef ROOFLINE_REAL /* the stream-copy program needs none of these */
#define ROOFLINE_REAL float
#define ROOFLINE_REALV float8
#define ROOFLINE_CHAINS 8
#endif

/* ROOFLINE_CHAINS chains of ROOFLINE_REALV, as many as the device's vector registers hold
 * with room to spare (roofline.cpp chooses them): fewer would leave FMA latency exposed, more
 * would spill. */
__kernel void fma_chains(__global ROOFLINE_REALV* out, const int iterations, const ROOFLINE_REAL b,
                         const ROOFLINE_REAL c) {
  const ROOFLINE_REALV bv = (ROOFLINE_REALV)(b), cv = (ROOFLINE_REALV)(c);
  const ROOFLINE_REALV base =
      (ROOFLINE_REALV)((ROOFLINE_REAL)get_global_id(0) * (ROOFLINE_REAL)1e-7);
  ROOFLINE_REALV a[ROOFLINE_CHAINS];
#pragma unroll
  for (int k = 0; k < ROOFLINE_CHAINS; ++k) a[k] = base + (ROOFLINE_REAL)(0.01 * k);
  for (int i = 0; i < iterations; ++i) {
#pragma unroll
    for (int k = 0; k < ROOFLINE_CHAINS; ++k) a[k] = fma(a[k], bv, cv);
  }
  ROOFLINE_REALV s = a[0];
#pragma unroll
  for (int k = 1; k < ROOFLINE_CHAINS; ++k) s += a[k];
  out[get_global_id(0)] = s;
}

__kernel void stream_copy_float4(__global const float4* restrict in,
                                 __global float4* restrict out) {
  const size_t i = get_global_id(0);
  out[i] = in[i];
}
