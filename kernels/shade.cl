/* The plain shading kernel: the work-items of one material with every light at an ordinary
 * distance, which is nearly all of them. It lists the others for shade_general.cl. Built
 * specialised to a scene's features or generic (samples.cl lists the build options). */
#include "samples.cl"

SHADE_SAMPLES_IN_MODE(shade_plain, MODE_PLAIN)

__kernel void shade(SHADE_PARAMETERS) {
  const ulong wi = get_global_id(0);
  /* The global size is a whole number of work-groups, so some work-items have nothing. */
  if (wi * ITEM >= args.count || REJECTED(args, state)) return;
  if (!shade_plain(SHADE_ARGUMENTS, wi * ITEM))
    state[CLSHADE_STATE_LIST + atomic_inc(state + CLSHADE_STATE_GENERAL)] =
        (uint)(args.tile_base / ITEM + wi);
}
