/* util_stab.h -- the suites that compare the stability analysis with time runs: seed the
 * coupled solver at the analysis' steady state plus a perturbation, step it, measure. */
#ifndef LCE_TEST_UTIL_STAB_H
#define LCE_TEST_UTIL_STAB_H

#include "split_impl.h"
#include "stability_impl.h"

/* The split's state (photochemistry, heat, rod shape and velocity) set to st's steady
 * state + eps x, x a real vector in the full unknowns (stability.h; NULL: none), before
 * any step.  s and st must be for the same parameters. */
void stab_seed(lce_split *s, const lce_stab *st, const double *x, double eps);

/* Fixed steps of dt from the seeded state to t_end, the tip's y every step into y[]
 * (t[] the times; at most nmax).  Returns the samples written. */
int stab_run(lce_split *s, double t_end, double *t, double *y, int nmax);

/* The eigenvalue of st (after lce_stab_eigen; im > 0) nearest the frequency omega [rad/s]. */
const lce_stab_mode *stab_near(const lce_stab *st, double omega);

/* The rotary share of the kinetic energy of the rod's own mode k (phi^T M_rot phi over
 * phi^T M phi, phi = Z phi_k): viscous damping acts on the translations only. */
double stab_rotary_share(const lce_stab *st, int k);

#endif
