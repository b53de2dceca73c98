/* light.h -- the light: pulse train in time, lit face and entering intensity per
 * cross-section (eqs. 14-15 with the convention of docs/keys.md).
 *
 * u = (sin alpha, cos alpha) points to the source; with tangent (cos th, sin th) the
 * top-face normal is (-sin th, cos th), so c = cos(th + alpha).  c >= 0: the top face
 * (z = +h/2) receives Jbar*c; c < 0: the bottom face receives Jbar*|c|.
 * Pure functions of the parameters: no state.
 */
#ifndef LCE_LIGHT_H
#define LCE_LIGHT_H

#include "params.h"

/* Jbar on the open interval that contains t (pulses: on during [k P, k P + pulse_on),
 * P = pulse_on + pulse_off).  Call it with the middle of a step: steps never straddle a
 * switch. [W/m^2] */
double lce_light_jbar(const lce_params *p, double t);

/* The first light switch strictly after t (INFINITY for steady light).  Switch times are
 * always the same doubles, k*P and k*P + pulse_on; a switch within 64 ulps of t (a clock
 * that landed just short of it) counts as reached, so the answer is never t itself nor
 * a 1e-16 s step away. */
double lce_light_next_switch(const lce_params *p, double t);

/* Lit fraction of the reference interval [a, b] of S (a <= b, [m]): the share of it
 * inside [lit_from, lit_to] L (1e-12 L slack for the rounding of lit_from*L).  For a
 * point (a == b): 1 inside, 0 outside.  The mesh puts nodes on the lit edges, so a
 * fraction strictly between 0 and 1 arises only on meshes too coarse for that. */
double lce_light_lit_fraction(const lce_params *p, double a, double b);

/* Entering intensity for n_cs cross-sections with lit fraction lit[i] (above) and angle
 * theta[i] [rad]: Jsurf[i] = lit[i]*Jbar*|cos(theta_i + alpha)| [W/m^2] (a partly lit
 * element takes the element-average exposure); face[i] = +1 (top lit, c >= 0) or -1
 * (bottom lit), also where unlit. */
void lce_light_surface(const lce_params *p, double jbar, int n_cs, const double *lit,
                       const double *theta, double *Jsurf, signed char *face);

/* ---- self-shadowing (key shadow = on; light_shade.c) --------------------------------
 * The beam is the polyline through n_v vertices j = 0..n_v-1 with reference arc length
 * S_v[j] (strictly increasing) [m], centre-line position x_v, y_v [m] and angle th_v
 * [rad]; between two vertices position and angle are linear in S.  The face point at S
 * is the centre-line point offset by h/2 along the normal (-sin th, cos th) to the lit
 * face (+ for c = cos(th + alpha) >= 0, the top face; - otherwise, the bottom face).  It
 * is lit when the ray from it toward the source, F + t u, t > 0, u = (sin alpha,
 * cos alpha), crosses no chord of the polyline except the chord holding S and one chord
 * on either side (the section's own neighbourhood: a genuine shadow needs the beam to
 * come back across the ray, at least sqrt(h/kappa) away in arc length).  The beam that
 * casts the shadow is its centre line (thickness zero); the clamp's support casts none.
 * If the coordinate across the ray, xi = x cos alpha - y sin alpha, is strictly
 * monotonic along the polyline (the lit face does not flip anywhere: every straight or
 * singly curved beam with |theta + alpha| < pi/2), no ray can cross the beam and every
 * fraction is exactly 1 without testing a ray (this is exact for a beam that does not
 * come within h/2 of its own face points).  */
typedef struct lce_shade lce_shade;

/* Workspace for polylines of up to n_v vertices (all memory of the shading; nothing is
 * kept between calls).  NULL on failure with *rc = LCE_EARG (n_v < 2) or LCE_ENOMEM. */
lce_shade *lce_light_shade_alloc(int n_v, int *rc);
void lce_light_shade_free(lce_shade *w);

/* frac[i] = the lit (unshaded) share of the interval [a[i], b[i]] of S, i = 0..n-1
 * (a[i] <= b[i], inside [S_v[0], S_v[n_v-1]]); for a point (a == b) 1 (lit) or 0.  The
 * shadow edges inside an interval are located by bisection on S to 1e-10 of its length,
 * so frac is continuous in the shape (a shadow narrower than the spacing of the vertices
 * and the interval ends is not seen).  Returns the number of intervals with frac < 1
 * (0: no shadow, every frac exactly 1), or LCE_EARG if n_v exceeds the workspace. */
int lce_light_shade(lce_shade *w, const lce_params *p, int n_v, const double *S_v,
                    const double *x_v, const double *y_v, const double *th_v, int n,
                    const double *a, const double *b, double *frac);

#endif
