/* test_stability.c -- the linear stability analysis (stability.h) against what it must
 * reproduce: the stages' semi-discrete right-hand sides and their fixed points (the
 * photochemistry's column kinetics and steady profile, the heat operator, the rod's
 * linearization against its own Newmark step), the damped cantilever in the dark
 * (exact: sigma = -c/2, omega^2 = omega_0^2 - c^2/4; the discrete modes against the
 * continuum's beta_n L = 1.8751, 4.6941 with the observed order), the full Jacobian
 * against finite differences of the coupled residual, the exact reduction against the
 * generalized eigenvalues of the full pencil (dggev), and the refusals.  The time-run
 * checks are in test_stability_runs.c. */
#include <check.h>
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "heat.h"
#include "photochem.h"
#include "rod_impl.h"
#include "stability_impl.h"
#include "util_check.h"
#include "util_scene.h"
#include "util_stab.h"

#define PI 3.14159265358979323846

/* oscill with a lit equilibrium: decay = on, tau = 1 s, damping 0.5 1/s, alpha 1.2 */
static void lit_scene(lce_params *p, const char *J)
{
    char kv[64];
    load(p, "oscill");
    set(p, "decay=on");
    set(p, "tau=1");
    set(p, "damping=0.5");
    set(p, "alpha=1.2");
    snprintf(kv, sizeof kv, "J=%s", J);
    set(p, kv);
}

static lce_stab *analysed(const lce_params *p, int nvec)
{
    char err[1024];
    int rc;
    ck_assert_msg(lce_stab_applies(p, err, sizeof err) == LCE_OK, "%s", err);
    lce_stab *st = lce_stab_alloc(p, &rc);
    ck_assert_msg(st != NULL, "alloc: %s", lce_strerror(rc));
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_stab_linearize(st, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(lce_stab_eigen(st, nvec, 16), LCE_OK);
    return st;
}

/* ---- the stages' semi-discrete pieces ------------------------------------------------ */

START_TEST(test_photo_column)
{
    /* lce_photo_column's derivatives against central differences, both faces; the steady
     * profile zeroes the rates to round-off and is the fixed point of lce_photo_step. */
    lce_params p;
    lit_scene(&p, "1000");
    set(&p, "U_minus_Delta=2e5");
    const int nz = p.n_z;
    double n[32], r[32], H[32], Pn[1024], PJ[32], Hn[1024], HJ[32], r2[32], H2[32], r1[32], H1[32];
    double worst = 0.0;
    for (int face = -1; face <= 1; face += 2) {
        const double Jin = 733.0;
        for (int j = 0; j < nz; j++) n[j] = 0.1 + 0.07 * j;
        lce_photo_column(&p, nz, face, Jin, n, r, H, Pn, PJ, Hn, HJ);
        double scale = 0.0;
        for (int k = 0; k < nz * nz; k++) scale = fmax(scale, fabs(Pn[k]));
        for (int k = 0; k <= nz; k++) {   /* k = nz: by Jin */
            const double h = k < nz ? 1e-6 : 1e-3;
            double x = k < nz ? n[k] : Jin;
            if (k < nz) n[k] = x + h; 
            lce_photo_column(&p, nz, face, k < nz ? Jin : Jin + h, n, r2, H2, NULL, NULL, NULL, NULL);
            if (k < nz) n[k] = x - h;
            lce_photo_column(&p, nz, face, k < nz ? Jin : Jin - h, n, r1, H1, NULL, NULL, NULL, NULL);
            if (k < nz) n[k] = x;
            for (int j = 0; j < nz; j++) {
                const double dr = (r2[j] - r1[j]) / (2 * h), dH = (H2[j] - H1[j]) / (2 * h);
                const double ar = k < nz ? Pn[j + nz * k] : PJ[j], aH = k < nz ? Hn[j + nz * k] : HJ[j];
                const double sr = k < nz ? scale : scale / Jin, sH = k < nz ? p.zeta / (p.h / nz / p.d) * Jin : p.zeta;
                worst = fmax(worst, fmax(fabs(dr - ar) / sr, fabs(dH - aH) / sH));
            }
        }
    }
    fprintf(stderr, "photo column: derivatives vs central differences, worst relative %.2e\n", worst);
    ck_assert_double_lt(worst, 1e-8);
    /* steady column: rates zero, and lce_photo_step leaves it where it is */
    lce_photo *ph = lce_photo_alloc(&p, 1, NULL);
    ck_assert_ptr_nonnull(ph);
    double rmax = 0.0, dmax = 0.0;
    const double Js[] = {0.0, 1.0, 300.0, 1e4, 1e6};
    for (size_t c = 0; c < sizeof Js / sizeof *Js; c++) {
        for (int face = -1; face <= 1; face += 2) {
            ck_assert_int_eq(lce_photo_column_steady(&p, nz, face, Js[c], n), LCE_OK);
            lce_photo_column(&p, nz, face, Js[c], n, r, NULL, Pn, NULL, NULL, NULL);
            /* the rate's zero to round-off: the error it implies in n, |rate| / |d rate/d n|,
             * in units of n's last place (n near 1 stores 1 - n only to eps) */
            for (int j = 0; j < nz; j++)
                rmax = fmax(rmax, fabs(r[j]) / fabs(Pn[j + nz * j]) / (2.220446049250313e-16 * fmax(n[j], 1e-300)));
            memcpy(ph->nc0, n, (size_t)nz * sizeof *n);
            signed char f = (signed char)face;
            double J = Js[c];
            ck_assert_int_eq(lce_photo_step(ph, 5e-4, &J, &f, &J, &f), LCE_OK);
            for (int j = 0; j < nz; j++) dmax = fmax(dmax, fabs(ph->nc[j] - n[j]));
        }
    }
    fprintf(stderr, "photo column steady: the rates' zero to %.2f ulp of n_c, one time step moves n_c by <= %.2e\n",
            rmax, dmax);
    ck_assert_double_lt(rmax, 4.0);
    ck_assert_double_lt(dmax, 1e-15);
    lce_photo_free(ph);
    /* decay = off under light: no steady state */
    set(&p, "decay=off");
    ck_assert_int_eq(lce_photo_column_steady(&p, nz, 1, 100.0, n), LCE_EARG);
}
END_TEST

START_TEST(test_heat_operator_fixed_point)
{
    /* K theta = bw .* H (the operator the analysis uses) is CN's fixed point: one CN step
     * (and one restart step, two backward-Euler halves) from it changes nothing. */
    lce_params p;
    load(&p, "bend");
    set(&p, "heat_model=cn");
    set(&p, "n_z=8");
    const int nz = p.n_z;
    double d[8], e[8], bw[8], H[8], th[8];
    lce_heat_operator(&p, nz, d, e, bw);
    for (int j = 0; j < nz; j++) H[j] = th[j] = bw[j] * 1e6 * exp(-0.4 * j);
    double ee[8];
    memcpy(ee, e, sizeof e);
    ck_assert_int_eq(LAPACKE_dptsv(LAPACK_COL_MAJOR, nz, 1, d, ee, th, nz), 0);
    for (int j = 0; j < nz; j++) H[j] = 1e6 * exp(-0.4 * j);
    lce_heat *ht = lce_heat_alloc(&p, 1, NULL);
    ck_assert_ptr_nonnull(ht);
    double worst = 0.0, scale = 0.0;
    for (int restart = 0; restart <= 1; restart++) {
        for (int j = 0; j < nz; j++) ht->T_n[j] = p.T_env + th[j];
        ck_assert_int_eq(lce_heat_step(ht, 1e-3, H, H, restart), LCE_OK);
        for (int j = 0; j < nz; j++) {
            worst = fmax(worst, fabs(ht->T[j] - ht->T_n[j]));
            scale = fmax(scale, fabs(th[j]));
        }
    }
    fprintf(stderr, "heat operator: a CN step from K theta = bw H moves T by %.2e K (theta up to %.3g K)\n",
            worst, scale);
    ck_assert_double_lt(worst, 1e-12 * scale);
    lce_heat_free(ht);
}
END_TEST

/* The static Jacobian K and the input derivatives D against central differences of the
 * residual; M and C against the Jacobian of the Newmark step, J(dt) = 2 M/dt^2 + C/dt +
 * (a part independent of dt), from three step sizes. */
START_TEST(test_rod_linearization)
{
    lce_params p;
    lit_scene(&p, "1000");
    set(&p, "gravity=9.81");
    set(&p, "eta=1e3");
    set(&p, "tip_mass=1e-7");
    set(&p, "tip_force_y=-1e-7");
    char err[512];
    lce_stab *st = lce_stab_alloc(&p, NULL);
    ck_assert_ptr_nonnull(st);
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    lce_rod *r = st->rod;
    const int N = st->N, ncs = st->n_cs;
    double *K = calloc((size_t)N * N, sizeof *K), *M = calloc((size_t)N * N, sizeof *M);
    double *C = calloc((size_t)N * N, sizeof *C), *D = calloc((size_t)N * 2 * ncs, sizeof *D);
    double *u = malloc((size_t)N * sizeof *u), *R1 = malloc((size_t)N * sizeof *u), *R2 = malloc((size_t)N * sizeof *u);
    double *eb = malloc((size_t)ncs * sizeof *eb), *ks = malloc((size_t)ncs * sizeof *ks);
    memcpy(u, st->u, (size_t)N * sizeof *u);
    memcpy(eb, st->eb, (size_t)ncs * sizeof *eb);
    memcpy(ks, st->ks, (size_t)ncs * sizeof *ks);
    ck_assert_int_eq(lce_rod_linearize(r, eb, ks, u, K, M, C, D, NULL), LCE_OK);
    double wk = 0.0, wd = 0.0, kmax = 0.0, dmax = 0.0;
    for (int k = 0; k < N * N; k++) kmax = fmax(kmax, fabs(K[k]));
    for (int k = 0; k < N * 2 * ncs; k++) dmax = fmax(dmax, fabs(D[k]));
    for (int c = 0; c < N; c++) {
        const double h = 1e-6 * (1.0 + fabs(u[c])), x = u[c];
        u[c] = x + h;
        lce_rod_eval(r, 0.0, eb, ks, u, R2, NULL);
        u[c] = x - h;
        lce_rod_eval(r, 0.0, eb, ks, u, R1, NULL);
        u[c] = x;
        for (int i = 0; i < N; i++) wk = fmax(wk, fabs((R2[i] - R1[i]) / (2 * h) - K[i + (size_t)N * c]));
    }
    for (int c = 0; c < 2 * ncs; c++) {
        double *v = c < ncs ? eb + c : ks + (c - ncs), x = *v, h = 1e-6 * (c < ncs ? 1e-2 : 1e2);
        *v = x + h;
        lce_rod_eval(r, 0.0, eb, ks, u, R2, NULL);
        *v = x - h;
        lce_rod_eval(r, 0.0, eb, ks, u, R1, NULL);
        *v = x;
        for (int i = 0; i < N; i++) wd = fmax(wd, fabs((R2[i] - R1[i]) / (2 * h) - D[i + (size_t)N * c]) * h / (h * 1.0));
    }
    fprintf(stderr, "rod: K against differences %.2e of %.3g, D %.2e of %.3g\n", wk, kmax, wd, dmax);
    ck_assert_double_lt(wk, 1e-7 * kmax);
    ck_assert_double_lt(wd, 1e-7 * dmax);
    /* M and C from the Newmark step's Jacobian (a dynamic rod at the same state, at rest;
     * without Kelvin-Voigt, whose step factor 1/(1 + zeta/dt) is not of the form C/dt: it
     * is checked by the dark cantilever and the seeded runs), on the plain Newmark step
     * (rho_inf = 1: generalized-alpha weights the residual's terms by alpha_m, alpha_f) */
    lce_params pd = p;
    pd.eta = 0.0;
    pd.rho_inf = 1.0;
    lce_rod *rd = lce_rod_alloc(&pd, st->S, st->n_s, NULL);
    ck_assert_ptr_nonnull(rd);
    rod_priv *P = rd->priv;
    memcpy(P->u_acc, u, (size_t)N * sizeof *u);
    memcpy(P->u, u, (size_t)N * sizeof *u);
    ck_assert_int_eq(lce_rod_linearize(rd, eb, ks, u, NULL, M, C, NULL, NULL), LCE_OK);
    const double ts = lce_rod_time_scale(rd), dts[3] = {1e-4, 2e-4, 4e-4};
    lce_band *J[3];
    for (int k = 0; k < 3; k++) {
        J[k] = lce_band_alloc(N, KB, KB);
        ck_assert_int_eq(lce_rod_eval(rd, dts[k], eb, ks, u, R1, J[k]), LCE_OK);
    }
    /* with a = 1/dt (scaled): J = 2 M a^2 + C a + S; from three a the M and C parts (the
     * node rows: the step's element rows are written in another form, D1 - lambda) */
    double wm = 0.0, wc = 0.0, mmax = 0.0, cmax = 0.0;
    for (int i = 0; i < N; i++) if (i % 5 < 3)
        for (int j = i - KB < 0 ? 0 : i - KB; j <= i + KB && j < N; j++) {
            double a[3], y[3];
            for (int k = 0; k < 3; k++) {
                a[k] = ts / dts[k];
                y[k] = *lce_band_ref(J[k], i, j);
            }
            /* y = 2 M a^2 + C a + S: second and first divided differences in a */
            const double d01 = (y[1] - y[0]) / (a[1] - a[0]), d12 = (y[2] - y[1]) / (a[2] - a[1]);
            const double m2 = (d12 - d01) / (a[2] - a[0]), Mij = m2 / 2.0;
            const double Cij = d01 - m2 * (a[0] + a[1]);
            wm = fmax(wm, fabs(Mij - M[i + (size_t)N * j]));
            wc = fmax(wc, fabs(Cij - C[i + (size_t)N * j]));
            mmax = fmax(mmax, fabs(M[i + (size_t)N * j]));
            cmax = fmax(cmax, fabs(C[i + (size_t)N * j]));
        }
    fprintf(stderr, "rod: M against the Newmark Jacobian %.2e of %.3g, C %.2e of %.3g\n", wm, mmax, wc, cmax);
    ck_assert_double_lt(wm, 1e-9 * mmax);
    ck_assert_double_lt(wc, 1e-7 * cmax);
    for (int k = 0; k < 3; k++) lce_band_free(J[k]);
    lce_rod_free(rd);
    free(K); free(M); free(C); free(D); free(u); free(R1); free(R2); free(eb); free(ks);
    lce_stab_free(st);
}
END_TEST

/* ---- the damped cantilever in the dark -------------------------------------------------- */

START_TEST(test_dark_cantilever)
{
    /* J = 0: the rod's own modes, damped by the viscous c.  With C = c M exactly
     * sigma_n = -c/2 and omega_n^2 = omega_0n^2 - c^2/4; here C = c M_translation (no
     * rotary damping), which to first order in c replaces c by c (1 - eps_n), eps_n the
     * rotary share of mode n's kinetic energy ((h/L)^2-small).  omega_0n from the
     * undamped run (same eigensolver), c = 0.5 and 20 1/s (c^2/4 then well above the
     * eigenvalues' round-off for mode 1).  Then omega_0n against the continuum's
     * (beta_n L)^2 sqrt(EI/(rho A L^4)) on uniform meshes, with the observed order. */
    const double bl[2] = {1.8751040687119611, 4.6940911329741745}, cs[2] = {0.5, 20.0};
    lce_params p;
    load(&p, "oscill");
    set(&p, "J=0");
    set(&p, "damping=0");
    lce_stab *st0 = analysed(&p, 0);
    int nw;
    const double *w = lce_stab_rod_omega(st0, &nw);
    double w0[2], eps[2];
    for (int k = 0; k < 2; k++) {
        const lce_stab_mode *md = stab_near(st0, w[k]);
        ck_assert_double_lt(fabs(md->re), 1e-9 * md->im);   /* undamped: on the axis */
        w0[k] = md->im;
        eps[k] = stab_rotary_share(st0, k);
    }
    double ws = 0.0, wo = 0.0;
    for (int ic = 0; ic < 2; ic++) {
        const double c = cs[ic];
        char kv[32];
        snprintf(kv, sizeof kv, "damping=%g", c);
        set(&p, kv);
        lce_stab *st = analysed(&p, 0);
        for (int k = 0; k < 2; k++) {
            const lce_stab_mode *md = stab_near(st, w0[k]);
            const double ce = c * (1.0 - eps[k]);
            const double es = fabs(md->re + 0.5 * ce) / (0.5 * c);
            const double eo = fabs(md->im * md->im - (w0[k] * w0[k] - 0.25 * ce * ce)) / (0.25 * c * c);
            fprintf(stderr, "dark, c = %g, mode %d: sigma %.12g, -c (1 - eps)/2 = %.12g (eps %.3e): "
                    "rel. %.2e of c/2; omega %.12g, omega^2 - (omega_0^2 - c^2 (1-eps)^2/4): rel. %.2e "
                    "of c^2/4\n", c, k + 1, md->re, -0.5 * ce, eps[k], es, md->im, eo);
            ws = fmax(ws, es);
            wo = fmax(wo, ic ? eo : 0.0);   /* c = 0.5: c^2/4 is below mode 1's round-off */
        }
        lce_stab_free(st);
    }
    ck_assert_double_lt(ws, 1e-8);
    ck_assert_double_lt(wo, 2e-5);
    /* Kelvin-Voigt eta alone: C = (eta/E) K (the moment's and, through the axial strain
     * rate, the axial force's), proportional to the stiffness of the straight dark beam,
     * so lambda^2 + (eta/E) omega_0^2 lambda + omega_0^2 = 0 exactly: sigma_n = -eta
     * omega_0n^2/(2E) and |lambda_n| = omega_0n; bending modes 1, 2 and the first axial
     * mode (the rod's own mode nearest (pi/2) sqrt(E/rho)/L), heavily damped at eta = 1e3 */
    const double wax = 0.5 * PI * sqrt(p.E / p.rho) / p.L;
    int kax = 0;
    for (int k = 1; k < nw; k++) if (fabs(w[k] - wax) < fabs(w[kax] - wax)) kax = k;
    const double wk[3] = {w0[0], w0[1], stab_near(st0, w[kax])->im};
    set(&p, "damping=0");
    set(&p, "eta=1e3");
    lce_stab *stk = analysed(&p, 0);
    double wkv = 0.0;
    for (int k = 0; k < 3; k++) {
        const double sig = -p.eta * wk[k] * wk[k] / (2.0 * p.E);
        const lce_stab_mode *best = NULL;
        for (int i = 0; i < stk->n_modes; i++) {
            const lce_stab_mode *md = &stk->modes[i];
            if (!best || fabs(hypot(md->re, md->im) - wk[k]) < fabs(hypot(best->re, best->im) - wk[k])) best = md;
        }
        const double es = fabs(best->re / sig - 1.0), em = fabs(hypot(best->re, best->im) / wk[k] - 1.0);
        fprintf(stderr, "dark, eta = %g, %s: sigma %.10g, -eta omega_0^2/(2E) = %.10g (rel. %.2e); "
                "|lambda|/omega_0 - 1 = %.2e\n", p.eta, k < 2 ? (k ? "bending mode 2" : "bending mode 1")
                : "axial mode 1", best->re, sig, es, em);
        wkv = fmax(wkv, fmax(es, em));
    }
    ck_assert_double_lt(wkv, 2e-7);
    lce_stab_free(stk);
    set(&p, "eta=0");
    lce_stab_free(st0);
    /* omega_0n / continuum on uniform meshes n_s = 16, 32, 64 */
    const double Ar = lce_area(&p), In = lce_inertia(&p);
    const double w_unit = sqrt(p.E * In / (p.rho * Ar * pow(p.L, 4)));
    double err[3][2];
    const int ns[3] = {16, 32, 64};
    set(&p, "damping=0");
    set(&p, "mesh_grade=1");
    for (int m = 0; m < 3; m++) {
        char kv[32];
        snprintf(kv, sizeof kv, "n_s=%d", ns[m]);
        set(&p, kv);
        lce_stab *st = analysed(&p, 0);
        w = lce_stab_rod_omega(st, &nw);
        for (int k = 0; k < 2; k++) err[m][k] = stab_near(st, w[k])->im / (bl[k] * bl[k] * w_unit) - 1.0;
        fprintf(stderr, "dark, uniform n_s = %d: omega_01, omega_02 / continuum - 1 = %.3e, %.3e\n", ns[m],
                err[m][0], err[m][1]);
        lce_stab_free(st);
    }
    for (int k = 0; k < 2; k++) {
        const double order = log(fabs(err[1][k] / err[2][k])) / log(2.0);
        fprintf(stderr, "dark mode %d: observed order %.2f\n", k + 1, order);
        ck_assert_double_gt(order, 1.8);
        ck_assert_double_lt(order, 2.3);
        ck_assert_double_lt(fabs(err[2][k]), 1e-3);
    }
}
END_TEST

/* ---- the full Jacobian and the reduction ---------------------------------------------- */

static void jacobian_fd_case(lce_params *p, const char *what)
{
    char err[1024];
    lce_stab *st = lce_stab_alloc(p, NULL);
    ck_assert_ptr_nonnull(st);
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    const int nf = st->nf;
    double *A = malloc((size_t)nf * nf * sizeof *A), *B = malloc((size_t)nf * nf * sizeof *B);
    double *x = malloc((size_t)nf * sizeof *x), *F1 = malloc((size_t)nf * sizeof *x), *F2 = malloc((size_t)nf * sizeof *x);
    ck_assert_int_eq(lce_stab_full_jacobian(st, A, B), LCE_OK);
    lce_stab_full_state(st, x);
    /* the steady state zeroes the residual (to the solvers' tolerance, relative to the
     * rows' scale |A| |x|) */
    ck_assert_int_eq(lce_stab_full_residual(st, x, F1), LCE_OK);
    double rmax = 0.0;
    for (int i = 0; i < nf; i++) {
        double s = 1e-300;
        for (int j = 0; j < nf; j++) s = fmax(s, fabs(A[i + (size_t)nf * j] * x[j]));
        rmax = fmax(rmax, fabs(F1[i]) / s);
    }
    double worst = 0.0;
    for (int j = 0; j < nf; j++) {
        const double h = 1e-6 * fmax(fabs(x[j]), j >= st->in ? (j >= st->iT && st->use_heat ? 1.0 : 1e-2) : 1e-2);
        const double xj = x[j];
        x[j] = xj + h;
        ck_assert_int_eq(lce_stab_full_residual(st, x, F2), LCE_OK);
        x[j] = xj - h;
        ck_assert_int_eq(lce_stab_full_residual(st, x, F1), LCE_OK);
        x[j] = xj;
        double cmax = 0.0, emax = 0.0;
        for (int i = 0; i < nf; i++) {
            cmax = fmax(cmax, fabs(A[i + (size_t)nf * j]));
            emax = fmax(emax, fabs((F2[i] - F1[i]) / (2 * h) - A[i + (size_t)nf * j]));
        }
        if (cmax > 0.0) worst = fmax(worst, emax / cmax);
        else ck_assert_double_lt(emax, 1e-6);
    }
    fprintf(stderr, "%s: full Jacobian (%d unknowns) against central differences: worst column "
            "relative %.2e; steady residual relative %.2e\n", what, nf, worst, rmax);
    ck_assert_double_lt(worst, 1e-6);
    ck_assert_double_lt(rmax, 1e-9);
    free(A); free(B); free(x); free(F1); free(F2);
    lce_stab_free(st);
}

START_TEST(test_jacobian_fd)
{
    lce_params p;
    lit_scene(&p, "1000");
    jacobian_fd_case(&p, "oscill lit, chemical");
    lit_scene(&p, "3000");
    set(&p, "effects=both");
    set(&p, "gravity=9.81");
    set(&p, "quad_s=2");
    set(&p, "U_minus_Delta=1e5");
    jacobian_fd_case(&p, "oscill lit, both effects, gravity, 2 sections");
}
END_TEST

/* Inverse iteration on the full pencil: x <- (A - s B)^{-1} B x (complex LU of the
 * unreduced n x n system, backward stable for the finite eigenvalue nearest s). */
static double complex pencil_eig(int n, const double *A, const double *B, double complex s)
{
    double complex *Mz = malloc((size_t)n * n * sizeof *Mz), *x = malloc((size_t)n * sizeof *x);
    double complex *y = malloc((size_t)n * sizeof *y), lam = s;
    lapack_int *piv = malloc((size_t)n * sizeof *piv);
    /* rows and columns equilibrated (eigenvalues unchanged; the entries span 1e-8 to 1e11) */
    double *rs = malloc((size_t)n * sizeof *rs), *cs = malloc((size_t)n * sizeof *cs);
    for (int i = 0; i < n; i++) {
        rs[i] = 0.0;
        for (int j = 0; j < n; j++) rs[i] = fmax(rs[i], fmax(fabs(A[i + (size_t)n * j]), fabs(B[i + (size_t)n * j])));
        rs[i] = rs[i] > 0.0 ? 1.0 / rs[i] : 1.0;
    }
    for (int j = 0; j < n; j++) {
        cs[j] = 0.0;
        for (int i = 0; i < n; i++) cs[j] = fmax(cs[j], rs[i] * fmax(fabs(A[i + (size_t)n * j]), fabs(B[i + (size_t)n * j])));
        cs[j] = cs[j] > 0.0 ? 1.0 / cs[j] : 1.0;
    }
    double *As = malloc((size_t)n * n * sizeof *As), *Bs = malloc((size_t)n * n * sizeof *Bs);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            As[i + (size_t)n * j] = rs[i] * A[i + (size_t)n * j] * cs[j];
            Bs[i + (size_t)n * j] = rs[i] * B[i + (size_t)n * j] * cs[j];
        }
    A = As;
    B = Bs;
    for (size_t k = 0; k < (size_t)n * n; k++) Mz[k] = A[k] - s * B[k];
    ck_assert_int_eq(LAPACKE_zgetrf(LAPACK_COL_MAJOR, n, n, Mz, n, piv), 0);
    for (int i = 0; i < n; i++) x[i] = 1.0 + 0.01 * (i % 7) + 0.1 * I * (i % 3);
    for (int it = 0; it < 40; it++) {
        int k = 0;
        for (int i = 1; i < n; i++) if (cabs(x[i]) > cabs(x[k])) k = i;
        const double complex xk = x[k];
        for (int i = 0; i < n; i++) x[i] /= xk;
        for (int i = 0; i < n; i++) {
            double complex v = 0.0;
            for (int j = 0; j < n; j++) v += B[i + (size_t)n * j] * x[j];
            y[i] = v;
        }
        ck_assert_int_eq(LAPACKE_zgetrs(LAPACK_COL_MAJOR, 'N', n, 1, Mz, n, piv, y, n), 0);
        lam = s + 1.0 / y[k];
        memcpy(x, y, (size_t)n * sizeof *x);
    }
    free(Mz); free(x); free(y); free(piv); free(rs); free(cs); free(As); free(Bs);
    return lam;
}

START_TEST(test_reduction_vs_pencil)
{
    /* The reduced ODE's eigenvalues are the finite generalized eigenvalues of the full
     * pencil (A, B) of the unreduced system (q, f, v, n_c, T): the 8 with the largest real
     * parts and |lambda| < 1e4 1/s against inverse iteration on A - s B from beside each. */
    lce_params p;
    lit_scene(&p, "3000");
    set(&p, "effects=both");
    lce_stab *st = analysed(&p, 0);
    const int nf = st->nf;
    double *A = malloc((size_t)nf * nf * sizeof *A), *B = malloc((size_t)nf * nf * sizeof *B);
    ck_assert_int_eq(lce_stab_full_jacobian(st, A, B), LCE_OK);
    int checked = 0;
    double worst = 0.0;
    for (int k = 0; k < st->n_modes && checked < 8; k++) {
        const lce_stab_mode *md = &st->modes[k];
        const double mag = hypot(md->re, md->im);
        if (mag > 1e4) continue;
        const double complex lam = md->re + I * md->im, s = lam * (1.0 + 1e-4) + 1e-3;
        const double complex ref = pencil_eig(nf, A, B, s);
        const double d = cabs(ref - lam) / fmax(mag, 1.0);
        fprintf(stderr, "  reduced %+.12e %+.12ei, full pencil %+.12e %+.12ei: %.2e\n", md->re, md->im,
                creal(ref), cimag(ref), d);
        worst = fmax(worst, d);
        checked++;
    }
    fprintf(stderr, "reduction: %d leading eigenvalues (%d unknowns reduced to %d) match the full pencil's "
            "to %.2e relative\n", checked, nf, st->m, worst);
    ck_assert_int_eq(checked, 8);
    ck_assert_double_lt(worst, 3e-8);
    free(A); free(B);
    lce_stab_free(st);
}
END_TEST

/* ---- where it applies --------------------------------------------------------------- */

START_TEST(test_refusals)
{
    char err[1024];
    lce_params p;
    lit_scene(&p, "1000");
    set(&p, "decay=off");
    ck_assert_int_eq(lce_stab_applies(&p, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "key 'decay'") && strstr(err, "--set"), "%s", err);
    fprintf(stderr, "refused: %s\n", err);
    lit_scene(&p, "1000");
    set(&p, "pulse_on=0.2");
    set(&p, "pulse_off=1");
    ck_assert_int_eq(lce_stab_applies(&p, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "key 'pulse_off'"), "%s", err);
    lit_scene(&p, "1000");
    set(&p, "inertia=off");
    ck_assert_int_eq(lce_stab_applies(&p, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "key 'inertia'"), "%s", err);
    /* dark: decay = off has the trivial equilibrium; it applies */
    load(&p, "oscill");
    set(&p, "J=0");
    ck_assert_int_eq(lce_stab_applies(&p, err, sizeof err), LCE_OK);
    /* light along the straight beam (the oscill scene, alpha = pi/2): every section at
     * grazing and dark, linearized by its odd part; with an axial tip load (internal
     * force) the even part would act back: refused */
    load(&p, "oscill");
    set(&p, "decay=on");
    set(&p, "tau=1");
    lce_stab *st = analysed(&p, 0);
    ck_assert_int_eq(st->info.n_graze_odd, st->n_cs);
    fprintf(stderr, "oscill, decay = on, tau = 1: one-sided at %d sections, leading %+.5f %+.3fi 1/s\n",
            st->info.n_graze_odd, st->modes[0].re, st->modes[0].im);
    lce_stab_free(st);
    set(&p, "tip_force_x=-1e-8");
    st = lce_stab_alloc(&p, NULL);
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(lce_stab_linearize(st, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "key 'alpha'") && strstr(err, "grazes") && strstr(err, "loaded"), "%s", err);
    fprintf(stderr, "refused: %s\n", err);
    lce_stab_free(st);
    /* shadow = on: where cos(theta + alpha) keeps its sign along the beam no shadow can
     * fall (light.h), the analysis is that of shadow = off to the last bit; where the lit
     * face changes along the beam it refuses */
    lit_scene(&p, "1000");
    lce_stab *off = analysed(&p, 0);
    set(&p, "shadow=on");
    lce_stab *on = analysed(&p, 0);
    ck_assert(on->modes[0].re == off->modes[0].re && on->modes[0].im == off->modes[0].im);
    lce_stab_free(on);
    lce_stab_free(off);
    set(&p, "alpha=1.65");    /* from below the horizontal: the clamp's bottom face lit */
    set(&p, "gravity=9.81");  /* ... and the tip bent down past grazing by its weight */
    st = lce_stab_alloc(&p, NULL);
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    fprintf(stderr, "alpha = 1.65, gravity, J = 1000: tip angle %.4f rad\n", st->info.tip_theta);
    ck_assert_int_eq(lce_stab_linearize(st, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "key 'shadow'"), "%s", err);
    fprintf(stderr, "refused: %s\n", err);
    lce_stab_free(st);
}
END_TEST

Suite *stability_suite(void);
Suite *stability_suite(void)
{
    Suite *s = suite_create("stability");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_photo_column);
    tcase_add_test(tc, test_heat_operator_fixed_point);
    tcase_add_test(tc, test_rod_linearization);
    tcase_add_test(tc, test_dark_cantilever);
    tcase_add_test(tc, test_jacobian_fd);
    tcase_add_test(tc, test_reduction_vs_pencil);
    tcase_add_test(tc, test_refusals);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(stability_suite());
}
