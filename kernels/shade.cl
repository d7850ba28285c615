/* The plain shading kernel: the work-items of one material with every light at an ordinary
 * distance, which is nearly all of them. It lists the others for shade_general.cl. Built
 * specialised to a scene's features or generic (samples.cl lists the build options). */
#include "samples.cl"

__kernel void shade(SHADE_PARAMETERS) {
  const ulong wi = get_global_id(0);
  /* The global size is a whole number of work-groups, so some work-items have nothing. */
  if (wi * W >= args.count || REJECTED(args, state)) return;
  if (!shade_samples(SHADE_ARGUMENTS, wi * W, MODE_PLAIN))
    state[CLSHADE_STATE_LIST + atomic_inc(state + CLSHADE_STATE_GENERAL)] =
        (uint)(args.tile_base / W + wi);
}

/* The general kernel rides along, never launched from this program (the general kernel a call
 * launches is always the generic program of shade_general.cl). Measured with clshade-bench on
 * PoCL 3.1, AVX2 (AMD EPYC, Zen 3): the plain kernel of a program that holds it alone shades the
 * bench scene 25 to 30% slower in precise mode (0.48 to 0.57 against 0.69 to 0.77 G
 * sample-lights/s, in one run of both); a trivial second kernel does not make up the difference.
 * Its work-group function is compiled only when a binary is stored, which the cold build pays. */
#include "shade_general.cl"
