/* The general shading kernel: any materials per work-item and, where a light is 1e-30 or 1e20
 * away, the robust path. Always built generic: it takes the work-items shade.cl listed, whichever
 * program listed them, so a specialised and a generic call give the same bits. */
#include "samples.cl"

SHADE_SAMPLES_IN_MODE(shade_general_mode, MODE_GENERAL)
SHADE_SAMPLES_IN_MODE(shade_robust_mode, MODE_ROBUST)

/* The work-items `shade` listed for this dispatch, each work-item taking every
 * get_global_size-th of the list: the host need not know how many there are to launch it. */
__kernel void shade_general(SHADE_PARAMETERS) {
  if (REJECTED(args, state)) return;
  const uint listed = state[CLSHADE_STATE_GENERAL];
  const ulong first = args.tile_base / ITEM, items = (args.count + ITEM - 1) / ITEM;
  for (uint k = (uint)get_global_id(0); k < listed; k += (uint)get_global_size(0)) {
    const ulong item = state[CLSHADE_STATE_LIST + k];
    if (item < first || item - first >= items) continue; /* another dispatch's */
    const ulong s = (item - first) * ITEM;
    if (!shade_general_mode(SHADE_ARGUMENTS, s)) shade_robust_mode(SHADE_ARGUMENTS, s);
  }
}
