/* The smallest kernel worth building: what the driver charges for any new program before the
 * code in it (clshade-bench --specialisation, DriverFloor). FLOOR_NONCE, a fresh value per build,
 * makes each program new to every cache. */
__constant uint floor_nonce = FLOOR_NONCE;

__kernel void driver_floor(__global float* a) {
  const size_t i = get_global_id(0);
  a[i] = a[i] * 2.0f + (float)(floor_nonce & 1u);
}
