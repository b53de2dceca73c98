/* rod_lin.c -- the rod linearized about a state, for the stability analysis (rod.h):
 * the static Jacobian of rod_static.c (the Hessian of Pi*), the mass and damping of the
 * dynamic step (rod_ec.c: consistent translational mass with the tip mass in node n,
 * lumped rotary inertia, viscous damping c on the translations, Kelvin-Voigt zeta =
 * eta/(E t_s) on the strain rates: the moment rows get zeta (theta_b' - theta_a')/dS,
 * and lambda = 1 + eps_bar + f.c/EA - zeta D1' gives the element rows -lambda dS c and
 * the rotation rows -lambda dS f.c_a,b their zeta dS (c, f.c_a, f.c_b) dD1/dq), and the derivatives of the equilibrium rows by the section inputs
 * eps_bar and kappa_s (eqs. 10-11 enter through lambda and M_e).  Dead loads (gravity,
 * the tip force) have no derivative.
 * test_rod checks M and C against the Jacobian of the Newmark step at two step sizes
 * and K, D against finite differences of the residual. */
#include <string.h>

#include "lce_error.h"
#include "rod_impl.h"

double lce_rod_time_scale(const lce_rod *r) { return ((const rod_priv *)r->priv)->t_scale; }

/* The mass rows of ec_mass_rows without the 2/dt^2 (M) or 1/dt (C, times c) factors. */
static void mass_damping(const rod_priv *P, double *M, double *C)
{
    const int N = P->N;
    for (int i = 0; i <= P->n; i++)
        for (int d = 0; d < 3; d++) {
            const int row = 5 * i + d;
            if (M) M[row + (size_t)N * row] = d < 2 ? P->m[i] : P->Jr[i];
            if (C) C[row + (size_t)N * row] = d < 2 ? P->c * P->m[i] : 0.0;
        }
    for (int e = 0; e < P->n; e++) {
        const double mo = rod_mass_off(P, e);
        for (int d = 0; d < 2; d++) {
            const int a = 5 * e + d, b = a + 5;
            const int ab[4][2] = {{a, b}, {b, a}, {a, a}, {b, b}};
            for (int k = 0; k < 4; k++) {
                const double s = k < 2 ? mo : -mo;
                if (M) M[ab[k][0] + (size_t)N * ab[k][1]] += s;
                if (C) C[ab[k][0] + (size_t)N * ab[k][1]] += P->c * s;
            }
        }
    }
}

/* Kelvin-Voigt: the moment's zeta dkappa/dt in the rotation rows, the axial strain rate
 * in the element rows (lambda = 1 + eb + f.c/EA - zeta dD1/dt, D1 = dr.c/(dS |c|^2)). */
static void kelvin_voigt(const rod_priv *P, const double *u, double *C)
{
    const int N = P->N;
    const double z = P->zeta;
    if (!(z > 0.0)) return;
    for (int e = 0; e < P->n; e++) {
        const int ra = 5 * e, rb = ra + 5, ta = ra + 2, tb = rb + 2, fr = ra + 3;
        const double ds = P->ds[e], kb = z / ds;
        C[ta + (size_t)N * ta] += kb;
        C[tb + (size_t)N * tb] += kb;
        C[ta + (size_t)N * tb] -= kb;
        C[tb + (size_t)N * ta] -= kb;
        chord ch;
        rod_chord(u[ta], u[tb], &ch);
        const double dr[2] = {u[rb] - u[ra], u[rb + 1] - u[ra + 1]}, cc = dot2(ch.c, ch.c);
        /* dD1/dq: r_a, r_b, theta_a, theta_b */
        const double dDa = (dot2(dr, ch.ca) - 2.0 * dot2(dr, ch.c) * dot2(ch.c, ch.ca) / cc) / (ds * cc);
        const double dDb = (dot2(dr, ch.cb) - 2.0 * dot2(dr, ch.c) * dot2(ch.c, ch.cb) / cc) / (ds * cc);
        /* the rows where lambda appears, with their factor -dS (c_x, c_y, f.c_a, f.c_b) */
        const double f[2] = {u[fr], u[fr + 1]};
        const int rows[4] = {fr, fr + 1, ta, tb};
        const double fac[4] = {ch.c[0], ch.c[1], dot2(f, ch.ca), dot2(f, ch.cb)};
        for (int k = 0; k < 4; k++) {
            double *row = C + rows[k];   /* row rows[k], column j at row[N j] */
            const double w = z * ds * fac[k];
            for (int j = 0; j < 2; j++) {
                row[(size_t)N * (ra + j)] += -w * ch.c[j] / (ds * cc);
                row[(size_t)N * (rb + j)] += w * ch.c[j] / (ds * cc);
            }
            row[(size_t)N * ta] += w * dDa;
            row[(size_t)N * tb] += w * dDb;
        }
    }
}

/* dR/d(eb_e), dR/d(ks_e) of rod_assemble, spread over the element's sections (the
 * element takes their mean: 1/nq each). */
static void input_rows(const lce_rod *r, const rod_priv *P, const double *u, double *D, double *cdir)
{
    const int N = P->N, n = P->n, nq = r->nq, ncs = nq * n;
    for (int e = 0; e < n; e++) {
        const int ta = 5 * e + 2, tb = ta + 5, fr = 5 * e + 3;
        const double f[2] = {u[fr], u[fr + 1]}, ds = P->ds[e];
        chord k;
        rod_chord(u[ta], u[tb], &k);
        if (cdir) {
            const double cn = sqrt(dot2(k.c, k.c));
            cdir[2 * e] = k.c[0] / cn;
            cdir[2 * e + 1] = k.c[1] / cn;
        }
        if (!D) continue;
        /* lambda = 1 + eb + f.c/EA: d lambda/d eb = 1; M_e/(EI/L) = kappa - ks L */
        const double re[4] = {-ds * dot2(f, k.ca), -ds * dot2(f, k.cb), -ds * k.c[0], -ds * k.c[1]};
        const int rows[4] = {ta, tb, fr, fr + 1};
        for (int q = 0; q < nq; q++) {
            double *De = D + (size_t)N * (size_t)(nq * e + q);
            double *Dk = D + (size_t)N * (size_t)(ncs + nq * e + q);
            for (int j = 0; j < 4; j++) De[rows[j]] = re[j] / nq;
            Dk[ta] = P->L / nq;
            Dk[tb] = -P->L / nq;
        }
    }
}

int lce_rod_linearize(lce_rod *r, const double *eps_bar, const double *kappa_s, const double *u,
                      double *K, double *M, double *C, double *D, double *cdir)
{
    rod_priv *P = r->priv;
    const int N = P->N, ncs = r->nq * P->n;
    const size_t NN = (size_t)N * (size_t)N;
    if (K) memset(K, 0, NN * sizeof *K);
    if (M) memset(M, 0, NN * sizeof *M);
    if (C) memset(C, 0, NN * sizeof *C);
    if (D) memset(D, 0, (size_t)N * (size_t)(2 * ncs) * sizeof *D);
    rod_element_means(r, eps_bar, kappa_s, P->eb_sub, P->ks_sub);
    if (K) {
        double rn;
        P->lu_ok = 0;        /* the band and the residual scratch are the rod's own */
        P->j_at_u = 0;
        P->r_at_u = 0;
        int rc = rod_assemble(P, u, P->eb_sub, P->ks_sub, P->R, P->J, &rn);
        if (rc != LCE_OK) return rc;
        for (int j = 0; j < N; j++)
            for (int i = j - KB < 0 ? 0 : j - KB; i <= j + KB && i < N; i++)
                K[i + (size_t)N * j] = *lce_band_ref(P->J, i, j);
    }
    mass_damping(P, M, C);
    if (C) kelvin_voigt(P, u, C);
    input_rows(r, P, u, D, cdir);
    /* clamp rows (rod_finish_rows): identity in K, nothing else */
    const int nclamp = P->clamp_end ? 2 : 1;
    for (int c = 0; c < nclamp; c++)
        for (int d = 0; d < 3; d++) {
            const int row = c ? 5 * P->n + d : d;
            for (int j = 0; j < N; j++) {
                if (M) M[row + (size_t)N * j] = 0.0;
                if (C) C[row + (size_t)N * j] = 0.0;
            }
            for (int j = 0; D && j < 2 * ncs; j++) D[row + (size_t)N * j] = 0.0;
        }
    for (size_t k = 0; K && k < NN; k++)
        if (!isfinite(K[k])) return LCE_ENAN;
    return LCE_OK;
}
