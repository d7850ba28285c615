/* The check of device samples before shading (enqueue_shade): built generic, once per precision,
 * storage and width. */
#include "samples.cl"

/* Device samples: counts the shaded samples with a NaN or infinite position or normal, and finds
 * the first (by its index in the call: tile_base is the dispatch's first sample), before
 * anything is shaded. Masked-out samples are never looked at. */
__kernel void validate_samples(SHADE_PARAMETERS) {
  const ulong wi = get_global_id(0);
  FOR_BLOCKS(blk) {
    const ulong s = wi * ITEM + blk * W;
    if (s >= args.count) return;
    intv bad = nonfinite_lanes(LOADV(px + s), LOADV(py + s), LOADV(pz + s)) |
               nonfinite_lanes(LOADV(nx_in + s), LOADV(ny_in + s), LOADV(nz_in + s));
    if (mask) {
#if W == 1
      bad = bad & (mask[s] != 0);
#else
      bad = bad & (CLSHADE_CAT(convert_, intv)(LOADV(mask + s)) != (intv)0);
#endif
    }
    if (!ANY(bad)) continue;
    LANE_INT lane_bad[W];
    STOREV(bad, lane_bad);
    for (uint j = 0; j < W; ++j) {
      if (!lane_bad[j]) continue;
      atomic_inc(state + CLSHADE_STATE_NONFINITE);
      atomic_min(state + CLSHADE_STATE_FIRST_NONFINITE, (uint)(args.tile_base + s + j));
    }
  }
}
