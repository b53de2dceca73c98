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

/* Entering intensity for n_cs cross-sections at reference arc length S[i] [m] with angle
 * theta[i] [rad]: Jsurf[i] = Jbar*|cos(theta_i + alpha)| [W/m^2] if S[i]/L lies in
 * [lit_from, lit_to] (with 1e-12 L slack for the rounding of lit_from*L), else 0;
 * face[i] = +1 (top lit, c >= 0) or -1 (bottom lit), also where unlit. */
void lce_light_surface(const lce_params *p, double jbar, int n_cs, const double *S,
                       const double *theta, double *Jsurf, signed char *face);

#endif
