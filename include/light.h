/* light.h -- the light: pulse train in time, lit face and entering intensity per
 * cross-section (eqs. 14-15 with the SCENES.md convention).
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

#endif
