/* mesh.h -- the elements along S: graded toward the clamp, with nodes on the edges of
 * the lit interval so that no element is partly lit. */
#ifndef LCE_MESH_H
#define LCE_MESH_H

#include "params.h"

/* Fill S[0..n_s] (S[0] = 0, S[n_s] = L) for p->n_s elements whose sizes grow
 * geometrically by the total ratio p->mesh_grade from the clamp to the tip, then move
 * the nearest interior nodes onto lit_from*L and lit_to*L.  LCE_OK, or LCE_EARG when
 * a lit edge inside the beam cannot get a node (too few elements). */
int lce_mesh_build(const lce_params *p, double *S);

/* Whether lce_mesh_build can honour p (every lit edge strictly inside the beam on a
 * node); LCE_OK, or LCE_EPARSE with "FILE:LINE: key 'n_s': ..." in err. */
int lce_mesh_validate(const lce_params *p, char *err, size_t errlen);

#endif
