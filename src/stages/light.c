/* light.c -- the light stage: pulse train in time, lit face and entering intensity per
 * cross-section.  Boundary conditions (14)-(15) of the paper with the docs/keys.md
 * convention: c = cos(theta + alpha); c >= 0 lights the top face (z = +h/2) with Jbar*c,
 * c < 0 the bottom face with Jbar*|c|; zero outside [lit_from, lit_to]*L.
 *
 * Pulses: on during [k P, k P + pulse_on), P = pulse_on + pulse_off, k = 0, 1, ...
 * Every switch time is computed by ONE formula, sw(k, on) = k*P (+ pulse_on), so the
 * value the driver receives from lce_light_next_switch() is bit-identical each time it
 * is recomputed and lce_light_jbar() classifies it the same way.
 */
#include "light.h"

#include <math.h>

static int pulsed(const lce_params *p) { return p->pulse_off > 0.0 && p->pulse_on > 0.0; }

/* The period index k with k*P <= t < (k+1)*P, with k*P rounded exactly as in next_switch. */
static double period_index(double t, double P)
{
    double k = floor(t / P);
    if (k * P > t) k -= 1.0;                 /* t/P rounded up across an integer */
    else if ((k + 1.0) * P <= t) k += 1.0;   /* ... or down */
    return k;
}

double lce_light_jbar(const lce_params *p, double t)
{
    if (!pulsed(p)) return p->J;
    double P = p->pulse_on + p->pulse_off;
    double k = period_index(t, P);
    return (t < k * P + p->pulse_on) ? p->J : 0.0;
}

double lce_light_next_switch(const lce_params *p, double t)
{
    if (!pulsed(p)) return INFINITY;
    double P = p->pulse_on + p->pulse_off;
    double k = period_index(t, P);
    /* Switches closer to t than `tol` count as reached: a driver whose clock landed a few
     * ulps short of a switch must not be sent a 1e-16 s step.  tol is far below any
     * meaningful step and far above the rounding of t. */
    double tol = 64.0 * 2.220446049250313e-16 * (fabs(t) + P);
    for (double kk = k; kk <= k + 2.0; kk += 1.0) {
        double on = kk * P, off = kk * P + p->pulse_on;
        if (on > t + tol) return on;
        if (off > t + tol) return off;
    }
    return (k + 3.0) * P; /* not reached: the loop spans two whole periods */
}

double lce_light_lit_fraction(const lce_params *p, double a, double b)
{
    double tol = 1e-12 * p->L;
    double s_from = p->lit_from * p->L - tol, s_to = p->lit_to * p->L + tol;
    if (!(b > a)) return (a >= s_from && a <= s_to) ? 1.0 : 0.0;
    double lo = fmax(a, s_from), hi = fmin(b, s_to);
    double f = hi > lo ? (hi - lo) / (b - a) : 0.0;
    return f > 1.0 - 1e-9 ? 1.0 : f < 1e-9 ? 0.0 : f;
}

void lce_light_surface(const lce_params *p, double jbar, int n_cs, const double *lit,
                       const double *theta, double *Jsurf, signed char *face)
{
    for (int i = 0; i < n_cs; i++) {
        double c = cos(theta[i] + p->alpha);        /* cosine of incidence on the top face */
        face[i] = (c >= 0.0) ? (signed char)1 : (signed char)-1;   /* eqs. (14)-(15) */
        Jsurf[i] = lit[i] * jbar * fabs(c);
    }
}
