/* The device-side alternative to the library's host light-list builder, for comparison
 * (bench/list_build.cpp): one work-item per tile tests every light's range against the tile's
 * box and appends the lights that reach it to the tile's slot of `capacity` entries. */
__kernel void tile_range_lists(__global const float* restrict boxes,   /* lo xyz, hi xyz per tile */
                               __global const float4* restrict lights, /* position, range */
                               const uint light_count, const uint capacity,
                               __global uint* restrict lists, __global uint* restrict counts) {
  const size_t t = get_global_id(0);
  const float lx = boxes[6 * t], ly = boxes[6 * t + 1], lz = boxes[6 * t + 2];
  const float hx = boxes[6 * t + 3], hy = boxes[6 * t + 4], hz = boxes[6 * t + 5];
  uint n = 0;
  for (uint i = 0; i < light_count; ++i) {
    const float4 l = lights[i];
    const float dx = fmax(fmax(lx - l.x, 0.0f), l.x - hx);
    const float dy = fmax(fmax(ly - l.y, 0.0f), l.y - hy);
    const float dz = fmax(fmax(lz - l.z, 0.0f), l.z - hz);
    if (dx * dx + dy * dy + dz * dz < l.w * l.w && n < capacity) lists[t * capacity + n++] = i;
  }
  counts[t] = n;
}
