/* rod_cf.c -- closed forms of the quasi-static clamped-free rod without gravity: f = 0 by
 * statics, so eqs. (6)-(7) integrate directly, no Newton and no LU.  Two methods: the
 * linear-theta element's discrete solution (LCE_ROD_EXACT_CF, 2nd order along S), and
 * with two Gauss sections per element a 4th-order quadrature of (6)-(7), the order-4
 * element with its own interpolation between the nodes (LCE_ROD_EXACT_CF4). */
#include "lce_error.h"
#include "rod_impl.h"

/* Order-4 element (below): theta at local coordinate xi of an element from angle ta
 * (length ds, section values k1, k2 of kappa_s at the Gauss points; k ds an angle). */
static inline double cf4_theta(double ds, double k1, double k2, double ta, double xi)
{
    return ta + ds * (0.5 * (k1 + k2) * xi + 0.5 * sqrt(3.0) * (k2 - k1) * (xi * xi - xi));
}

/* One order-4 element over [0, xi] (e1, e2: eps_bar at the Gauss points): the position
 * increment (dx, dy) by 3-point Gauss on [0, xi] and theta(xi). */
static void cf4_partial(double ds, double k1, double k2, double e1, double e2, double ta,
                     double xi, double *dx, double *dy, double *th)
{
    static const double G3X[3] = {0.11270166537925831, 0.5, 0.88729833462074169};
    static const double G3W[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
    const double eb = 0.5 * (e1 + e2), de = sqrt(3.0) * (e2 - e1);
    double x = 0.0, y = 0.0;
    for (int g = 0; g < 3; g++) {
        const double z = xi * G3X[g], t = cf4_theta(ds, k1, k2, ta, z);
        const double w = xi * G3W[g] * ds * (1.0 + eb + de * (z - 0.5));
        x += w * cos(t);
        y += w * sin(t);
    }
    *dx = x;
    *dy = y;
    *th = cf4_theta(ds, k1, k2, ta, xi);
}

/* Closed form of 4th order along S (quad_s = 2, EXACT_CF): with f = 0, eqs. (6)-(7) are
 * theta' = kappa_s, r' = (1 + eps_bar) t(theta).  On each element kappa_s and eps_bar are
 * interpolated linearly through their values at the two Gauss sections xi+-, so
 *   theta(xi) = theta_a + dS [kbar xi + sqrt(3) (k2 - k1) (xi^2 - xi)/2],
 *   theta_b = theta_a + dS kbar   (2-point Gauss: exact for cubic kappa_s),
 * and r_b - r_a = dS int_0^1 (1 + eps) t(theta) dxi by 3-point Gauss.  The interpolation
 * error of theta is odd about the element midpoint, so it cancels in both rules at leading
 * order: tip error O(dS^4) (measured in test_rod.c).  The light sees theta(xi+-).  A
 * uniform kappa_s is no longer integrated exactly (3-point Gauss on the arc: relative
 * error ~ (dS kappa)^6/2e6, 6e-12 at dS kappa = 0.15). */
static int solve_exact_cf4(lce_rod *r, rod_priv *P, double dts, const double *eb,
                           const double *ks, int *iters)
{
    (void)dts;
    (void)eb;
    (void)ks;
    (void)iters;
    const double L = P->L;
    double *u = P->u;
    u[0] = u[1] = u[2] = 0.0;
    int finite = 1;
    for (int e = 0; e < P->n; e++) {
        const int a = 5 * e;
        const double ds = P->ds[e], k1 = P->ksq[2 * e] * L, k2 = P->ksq[2 * e + 1] * L;
        double dx, dy, thb;
        cf4_partial(ds, k1, k2, P->ebq[2 * e], P->ebq[2 * e + 1], u[a + 2], 1.0, &dx, &dy, &thb);
        u[a + 3] = u[a + 4] = 0.0;
        u[a + 5] = u[a] + dx;
        u[a + 6] = u[a + 1] + dy;
        u[a + 7] = thb;                                 /* 2-point Gauss of kappa_s */
        finite &= isfinite(u[a + 5]) && isfinite(u[a + 6]) && isfinite(u[a + 7]);
    }
    r->n_hist = 1;
    r->res_hist[0] = 0.0;
    r->residual = 0.0;
    return finite ? LCE_OK : LCE_ENAN;
}

/* Quasi-static clamped-free without gravity: the translation rows (8) with f_n = 0 at
 * the free end give f_e = 0 for every element (f' = 0, f(L) = 0), hence M_e = 0 by the
 * rotation rows (9), kappa_e = kappa_s_e by (11), theta by cumulative sums and r by the
 * chord sums of (6) with lambda_e = 1 + eps_bar_e.  This is the discrete solution the
 * Newton path converges to (same equations, no iteration): tested to round-off. */
static int solve_exact_cf(lce_rod *r, rod_priv *P, double dts, const double *eb,
                          const double *ks, int *iters)
{
    (void)dts;
    (void)iters;
    double *u = P->u;
    const double L = P->L;
    u[0] = u[1] = u[2] = 0.0;
    int finite = 1;
    for (int e = 0; e < P->n; e++) {
        const int a = 5 * e;
        const double ds = P->ds[e], d = 0.5 * ds * ks[e] * L, tm = u[a + 2] + d;
        const double lam = (1.0 + eb[e]) * ds, sc = rod_sinc(d);
        u[a + 3] = u[a + 4] = 0.0;
        u[a + 7] = u[a + 2] + 2.0 * d;                 /* kappa_e = kappa_s_e, eq. (7) */
        u[a + 5] = u[a] + lam * sc * cos(tm);          /* eq. (6), exact chord */
        u[a + 6] = u[a + 1] + lam * sc * sin(tm);
        finite &= isfinite(u[a + 5]) && isfinite(u[a + 6]) && isfinite(u[a + 7]);
    }
    r->n_hist = 1;
    r->res_hist[0] = 0.0;
    r->residual = 0.0;
    return finite ? LCE_OK : LCE_ENAN;
}

/* theta at local coordinate xi of element e of the order-4 element in state u: quadratic
 * through the section values of kappa_s (the light sees it at the sections and the probe) */
static double theta_cf4(const lce_rod *r, const double *u, int e, double xi)
{
    const rod_priv *P = r->priv;
    const double L = P->L;
    return cf4_theta(P->ds[e], P->ksq[2 * e] * L, P->ksq[2 * e + 1] * L, u[5 * e + 2], xi);
}

/* Shape inside element e: theta quadratic and r' = (1 + eps) t(theta) with the 3-point
 * Gauss rule on [0, xi] (xi = 1 reproduces node e + 1 exactly). */
static void shape_cf4(const lce_rod *r, int e, double xi, double *x, double *y, double *th)
{
    const rod_priv *P = r->priv;
    const double ta = r->theta[e], ds = r->S[e + 1] - r->S[e];
    double dx, dy;
    cf4_partial(ds, P->ksq[2 * e], P->ksq[2 * e + 1], P->ebq[2 * e], P->ebq[2 * e + 1], ta, xi,
                &dx, &dy, th);
    *x = r->x[e] + dx;
    *y = r->y[e] + dy;
}

const rod_method rod_method_exact_cf = {"quasi-static-exact-f0", solve_exact_cf, rod_theta_linear,
                                        rod_shape_linear, 2, 0, 0, 1, 0, 1.0};
const rod_method rod_method_exact_cf4 = {"quasi-static-exact-f0-order4", solve_exact_cf4,
                                         theta_cf4, shape_cf4, 4, 0, 0, 1, 2, 1.0};
