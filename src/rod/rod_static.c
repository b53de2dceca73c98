/* rod_static.c -- the equilibrium equations of the rod (rod.c: node translation (8),
 * node rotation (9), element constraint (6) with (10)-(11)), their Jacobian (the
 * symmetric indefinite Hessian of Pi*), the boundary rows of Table 1 that every assembler
 * ends with (rod_finish_rows), and the quasi-static solver: Newton (rod_newton.c) with
 * load increments when it fails. */
#include <string.h>

#include "lce_error.h"
#include "rod_impl.h"

#define MAXSUB 64         /* load increments (quasi-static) */

static void clamp_row(rod_priv *P, lce_band *J, int row, double *R, double val)
{
    R[row] = val;
    if (!J) return;
    int j0 = row - KB < 0 ? 0 : row - KB, j1 = row + KB > P->N - 1 ? P->N - 1 : row + KB;
    for (int j = j0; j <= j1; j++) *lce_band_ref(J, row, j) = 0.0;
    *lce_band_ref(J, row, row) = 1.0;
}

/* Scaled residual norm: RMS over the rows, translation rows divided by the force
 * magnitude, rotation rows by force + moment magnitudes, constraint rows as they are. */
static double res_norm(const rod_priv *P, const double *R, double fmax, double mmax)
{
    const double w[5] = {1.0 / (1.0 + fmax), 1.0 / (1.0 + fmax), 1.0 / (1.0 + fmax + mmax), 1.0, 1.0};
    double s = 0.0;
    for (int i = 0, d = 0; i < P->N; i++, d = d == 4 ? 0 : d + 1) {   /* d = i % 5 */
        const double v = R[i] * w[d];
        s += v * v;
    }
    return sqrt(s / P->N);
}


/* The dead tip load F (scaled, times the load factor) in the translation rows of node n:
 * residual = internal + inertia - F.  Shared by both assemblers. */
void rod_tip_rows(const rod_priv *P, double *R)
{
    R[5 * P->n] -= P->Fx * P->lf;
    R[5 * P->n + 1] -= P->Fy * P->lf;
}

/* Table 1: the clamp rows at S = 0 (and at S = L for clamped-clamped) replace their
 * equations by identity rows; then the scaled residual norm.  Shared by both assemblers. */
int rod_finish_rows(rod_priv *P, const double *u, double *R, lce_band *J, double fmax,
                    double mmax, double *rn)
{
    for (int d = 0; d < 3; d++) clamp_row(P, J, d, R, u[d]);
    if (P->clamp_end) {
        const int b = 5 * P->n;
        clamp_row(P, J, b, R, u[b] - 1.0);
        clamp_row(P, J, b + 1, R, u[b + 1]);
        clamp_row(P, J, b + 2, R, u[b + 2]);
    }
    *rn = res_norm(P, R, fmax, mmax);
    return *rn <= 1e300 ? LCE_OK : LCE_ENAN;
}

/* Residual R (and Jacobian J if not NULL) of the equilibrium equations at u (scaled).
 * Returns the scaled RMS norm of R in *rn (res_norm: translation and rotation rows divided
 * by their force / moment magnitudes), LCE_OK or LCE_ENAN. */
int rod_assemble(rod_priv *P, const double *u, const double *eb, const double *ks,
                 double *R, lce_band *J, double *rn)
{
    const int n = P->n;
    const double ia = 1.0 / P->a, L = P->L;   /* ia: scaled compliance 1/EA */
    double fmax = 0.0, mmax = 0.0;
    if (J) lce_band_zero(J);
    memset(R, 0, (size_t)P->N * sizeof *R);
    for (int i = 0; i <= n; i++) R[5 * i + 1] += P->m[i] * (P->g * P->lf);   /* gravity */
    for (int e = 0; e < n; e++) {
        const int ra = 5 * e, rb = 5 * e + 5;   /* node slots */
        const int ta = ra + 2, tb = rb + 2, fr = ra + 3;
        const double ds = P->ds[e];
        const double f[2] = {u[fr], u[fr + 1]};
        chord k;
        rod_chord(u[ta], u[tb], &k);
        const double fc = dot2(f, k.c), fca = dot2(f, k.ca), fcb = dot2(f, k.cb);
        const double lam = 1.0 + eb[e] + fc * ia;
        const double Mt = (u[tb] - u[ta]) / ds - ks[e] * L;   /* M_e / (EI/L), eq. (11) */
        if (fabs(f[0]) > fmax) fmax = fabs(f[0]);
        if (fabs(f[1]) > fmax) fmax = fabs(f[1]);
        if (fabs(Mt) + fabs(u[tb] - u[ta]) / ds > mmax) mmax = fabs(Mt) + fabs(u[tb] - u[ta]) / ds;
        /* translation rows (8): f_{i-1} - f_i */
        for (int d = 0; d < 2; d++) {
            R[ra + d] -= f[d];
            R[rb + d] += f[d];
        }
        /* rotation rows (9) */
        R[ta] += -Mt - ds * lam * fca;
        R[tb] += Mt - ds * lam * fcb;
        /* constraint rows (6) */
        for (int d = 0; d < 2; d++) R[fr + d] = u[rb + d] - u[ra + d] - lam * ds * k.c[d];
        if (!J) continue;
        for (int d = 0; d < 2; d++) {
            lce_band_add(J, ra + d, fr + d, -1.0);
            lce_band_add(J, rb + d, fr + d, 1.0);
            lce_band_add(J, fr + d, ra + d, -1.0);
            lce_band_add(J, fr + d, rb + d, 1.0);
        }
        const double kb = 1.0 / ds;
        lce_band_add(J, ta, ta, kb - ds * (lam * dot2(f, k.caa) + fca * fca * ia));
        lce_band_add(J, tb, tb, kb - ds * (lam * dot2(f, k.cbb) + fcb * fcb * ia));
        double x = -kb - ds * (lam * dot2(f, k.cab) + fca * fcb * ia);
        lce_band_add(J, ta, tb, x);
        lce_band_add(J, tb, ta, x);
        for (int d = 0; d < 2; d++) {
            double xa = -ds * (lam * k.ca[d] + fca * k.c[d] * ia);
            double xb = -ds * (lam * k.cb[d] + fcb * k.c[d] * ia);
            lce_band_add(J, ta, fr + d, xa);
            lce_band_add(J, fr + d, ta, xa);
            lce_band_add(J, tb, fr + d, xb);
            lce_band_add(J, fr + d, tb, xb);
            for (int d2 = 0; d2 < 2; d2++)
                lce_band_add(J, fr + d, fr + d2, -ds * k.c[d] * k.c[d2] * ia);
        }
    }
    rod_tip_rows(P, R);
    return rod_finish_rows(P, u, R, J, fmax, mmax, rn);
}

/* Quasi-static Newton; failures from the last iterate are retried with 2, 4, ... MAXSUB
 * load increments of (eps_bar, kappa_s) from the accepted (equilibrium) state. */
static int solve_static(lce_rod *r, rod_priv *P, double dts, const double *eb, const double *ks,
                        int *iters)
{
    const int n = P->n, N = P->N;
    int rc = rod_newton(r, P, 0, dts, eb, ks, iters);
    for (int nsub = 2; nsub <= MAXSUB && rc != LCE_OK; nsub *= 2) {
        memcpy(P->u, P->u_acc, (size_t)N * sizeof *P->u);
        P->lu_ok = 0;
        rc = LCE_OK;
        for (int j = 1; j <= nsub && rc == LCE_OK; j++) {
            double s = (double)j / nsub;
            for (int e = 0; e < n; e++) {
                P->eb_sub[e] = P->eb_acc[e] + s * (eb[e] - P->eb_acc[e]);
                P->ks_sub[e] = P->ks_acc[e] + s * (ks[e] - P->ks_acc[e]);
            }
            P->lf = j == nsub ? 1.0 : P->lf_acc + s * (1.0 - P->lf_acc);
            rc = rod_newton(r, P, 0, dts, j == nsub ? eb : P->eb_sub, j == nsub ? ks : P->ks_sub,
                        iters);
        }
        P->lf = 1.0;
        r->load_substeps = nsub;
    }
    return rc;
}

const rod_method rod_method_static = {"quasi-static-newton", solve_static, rod_theta_linear,
                                      rod_shape_linear, 2, 0, 1, 0, 0, 1.0};
