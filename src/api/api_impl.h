/* api_impl.h -- what the command line (src/cli/) takes from a public scene handle and the
 * public API does not give a library user: the lce_params inside it, to hand to the
 * modules the API does not cover (a run with provenance and checkpoints, fit, cycle,
 * the stability command's folder; docs/api.md "What the command line still does
 * itself").  Not installed, not exported. */
#ifndef LCE_API_IMPL_H
#define LCE_API_IMPL_H

#include "lcebeam.h"
#include "params.h"

/* The scene's parameters (borrowed, valid while sc lives and is not set); NULL for NULL. */
const lce_params *lce_api_scene_params(const lcebeam_scene *sc);

#endif
