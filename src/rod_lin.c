/* rod_lin.c -- the rod linearized about a state, for the stability analysis (rod.h):
 * the static Jacobian of rod_static.c (the Hessian of Pi*), the mass and damping of the
 * dynamic step (rod_ec.c: consistent translational mass, lumped rotary inertia, viscous
 * damping c on the translations), and the derivatives of the equilibrium rows by the
 * section inputs eps_bar and kappa_s (eqs. 10-11 enter through lambda and M_e).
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
        const double mo = MASS_MIX * P->ds[e] / 6.0;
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
