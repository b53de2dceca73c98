/* rod_elem.c -- geometry of the linear-theta element (rod.c): the chord c_e = sinc(d)
 * t(tm) and its theta-derivatives, h = 1/sinc with derivatives, the divided difference of
 * d/sin(d) that the energy-conserving step needs (rod_ec.c), and the axial strain
 * measure.  Pure functions of the angles (and of u for the strain): no state. */
#include <math.h>

#include "rod_impl.h"

/* s = sin(d)/d and its first two derivatives; series below 0.1 (truncation < 1e-17). */
void rod_sinc3(double d, double *s, double *s1, double *s2)
{
    if (fabs(d) < 0.1) {
        double q = d * d;
        *s = rod_sinc_series(d);
        *s1 = d * (-1.0 / 3 + q * (1.0 / 30 + q * (-1.0 / 840 + q * (1.0 / 45360
                                                   - q * (1.0 / 3991680)))));
        *s2 = -1.0 / 3 + q * (1.0 / 10 + q * (-1.0 / 168 + q * (1.0 / 6480 - q * (1.0 / 443520))));
    } else {
        double sn = sin(d), cs = cos(d);
        *s = sn / d;
        *s1 = (d * cs - sn) / (d * d);
        *s2 = -*s - 2 * *s1 / d;
    }
}

void rod_chord(double ta, double tb, chord *k)
{
    double tm = 0.5 * (ta + tb), d = 0.5 * (tb - ta), s, s1, s2;
    rod_sinc3(d, &s, &s1, &s2);
    double T[2] = {cos(tm), sin(tm)}, Nn[2] = {-T[1], T[0]};
    for (int j = 0; j < 2; j++) {
        k->c[j] = s * T[j];
        k->ca[j] = 0.5 * (s * Nn[j] - s1 * T[j]);
        k->cb[j] = 0.5 * (s * Nn[j] + s1 * T[j]);
        k->caa[j] = 0.25 * (s2 - s) * T[j] - 0.5 * s1 * Nn[j];
        k->cbb[j] = 0.25 * (s2 - s) * T[j] + 0.5 * s1 * Nn[j];
        k->cab[j] = -0.25 * (s + s2) * T[j];
    }
}

/* h = 1/sinc and its first two derivatives. */
void rod_hinv(double d, double *h, double *h1, double *h2)
{
    double s, s1, s2;
    rod_sinc3(d, &s, &s1, &s2);
    *h = 1.0 / s;
    *h1 = -s1 / (s * s);
    *h2 = -s2 / (s * s) + 2.0 * s1 * s1 / (s * s * s);
}

/* Divided difference H = (h(d1) - h(d0))/(d1 - d0) = int_0^1 h'(d0 + tau (d1 - d0)) dtau
 * of h(d) = d/sin(d), and, if H1 != NULL, dH/dd1.  For |d0|, |d1| < 0.3 (the usual case)
 * from the series h = sum_k HC[k] x^k, x = d^2, exact in the limit d0 -> d1:
 *   H = (d0 + d1) sum_k HC[k] G_k,  G_k = (x1^k - x0^k)/(x1 - x0)
 * with G_0 = 0, G_1 = 1, G_k = (x0 + x1) G_(k-1) - x0 x1 G_(k-2) (no cancellation);
 * else by 4-point Gauss on h' (error ~ |d1 - d0|^8). */
void rod_hdiv(double d0, double d1, double *H, double *H1)
{
    static const double HC[10] = {0.0, 1.0 / 6, 7.0 / 360, 31.0 / 15120, 127.0 / 604800,
                                  2.13360456416011963e-05, 2.16334744277865964e-06,
                                  2.19232713445676397e-07, 2.22139308539204141e-08,
                                  2.25076747955678672e-09};
    const double x0 = d0 * d0, x1 = d1 * d1;
    if (x0 < 0.09 && x1 < 0.09) {
        /* truncation sum_{k>K} HC[k] 2k |d|^(2k-1): < 6e-19 (K = 9, |d| < 0.3),
         * < 4e-19 (K = 6, |d| < 0.1) */
        const int K = (x0 < 0.01 && x1 < 0.01) ? 6 : 9;
        const double sa = x0 + x1, pb = x0 * x1;
        double g2 = 0.0, g1 = 1.0, q2 = 0.0, q1 = 0.0, a = HC[1], b = 0.0;
        for (int k = 2; k <= K; k++) {   /* g = G_k, q = dG_k/dx1 (only for H1) */
            const double g = sa * g1 - pb * g2;
            a += HC[k] * g;
            if (H1) {
                const double q = g1 + sa * q1 - x0 * g2 - pb * q2;
                b += HC[k] * q;
                q2 = q1;
                q1 = q;
            }
            g2 = g1;
            g1 = g;
        }
        *H = (d0 + d1) * a;
        if (H1) *H1 = a + 2.0 * d1 * (d0 + d1) * b;
        return;
    }
    static const double X[4] = {0.0694318442029737, 0.3300094782075719,
                                0.6699905217924281, 0.9305681557970263};
    static const double W[4] = {0.1739274225687269, 0.3260725774312731,
                                0.3260725774312731, 0.1739274225687269};
    double a = 0.0, b = 0.0;
    for (int k = 0; k < 4; k++) {
        double h, h1, h2;
        rod_hinv(d0 + X[k] * (d1 - d0), &h, &h1, &h2);
        a += W[k] * h1;
        b += W[k] * X[k] * h2;
    }
    *H = a;
    if (H1) *H1 = b;
}

/* Axial strain measure D1 - 1 of element e at state u (for N_n = EA (D1 - 1 - eps_bar)). */
double rod_axial_strain(const rod_priv *P, const double *u, int e)
{
    chord k;
    rod_chord(u[5 * e + 2], u[5 * e + 7], &k);
    double dr[2] = {u[5 * e + 5] - u[5 * e], u[5 * e + 6] - u[5 * e + 1]};
    return dot2(dr, k.c) / (P->ds[e] * dot2(k.c, k.c)) - 1.0;
}

/* theta at local coordinate xi of element e in state u: linear between the nodes */
double rod_theta_linear(const lce_rod *r, const double *u, int e, double xi)
{
    (void)r;
    return (1.0 - xi) * u[5 * e + 2] + xi * u[5 * e + 7];
}

/* Shape inside element e: theta linear and r' = lambda_e t(theta) (chord of the partial
 * element); xi = 1 is node e + 1 itself (the constraint holds to the solver tolerance). */
void rod_shape_linear(const lce_rod *r, int e, double xi, double *x, double *y, double *th)
{
    const double ta = r->theta[e], ds = r->S[e + 1] - r->S[e];
    const double d = 0.5 * xi * (r->theta[e + 1] - ta), sc = rod_sinc(d);
    const double l = r->stretch[e] * ds * xi * sc;
    if (xi >= 1.0) {
        *x = r->x[e + 1];
        *y = r->y[e + 1];
        *th = r->theta[e + 1];
        return;
    }
    *x = r->x[e] + l * cos(ta + d);
    *y = r->y[e] + l * sin(ta + d);
    *th = ta + 2.0 * d;
}
