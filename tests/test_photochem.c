/* test_photochem.c -- Beer-Lambert (eq. 5), the cis kinetics (eq. 2), the heat source
 * (eq. 4) and the strain moments (eqs. 1, 10, 11) against known answers, with measured
 * orders of convergence. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "photochem.h"
#include "util_check.h"

static const double PI = 3.14159265358979323846;

static lce_params base(int n_z)
{
    lce_params p;
    lce_params_defaults(&p);
    p.n_z = n_z;
    p.decay = 0;
    return p;
}

/* Entering intensity as a function of time: Jbar cos(w t + phase), lit face by the sign
 * (the docs/keys.md rule with theta = w t + phase, alpha = 0). */
typedef struct { double Jbar, w, phase; int fixed_face; } light_t;

static void surf(const light_t *L, double t, double *J, signed char *f)
{
    double c = cos(L->w * t + L->phase);
    if (L->fixed_face) c = L->fixed_face > 0 ? fabs(c) : -fabs(c);
    *f = c >= 0 ? 1 : -1;
    *J = L->Jbar * fabs(c);
}

/* Advance one cross-section N steps to t_end; returns the object (caller frees). */
static lce_photo *run(const lce_params *p, const light_t *L, double t_end, int N)
{
    lce_photo *ph = lce_photo_alloc(p, 1, NULL);
    ck_assert_ptr_nonnull(ph);
    double dt = t_end / N;
    for (int n = 0; n < N; n++) {
        double J0, J1;
        signed char f0, f1;
        surf(L, n * dt, &J0, &f0);
        surf(L, (n + 1) * dt, &J1, &f1);
        ck_assert_int_eq(lce_photo_step(ph, dt, &J0, &f0, &J1, &f1), LCE_OK);
        lce_photo_accept(ph);
    }
    return ph;
}

/* Exact photobleaching (decay off, constant J0 on top, s = Gamma J0 t): layer averages.
 * With A = e^s - 1 and x = depth/d:  1 - n_c = e^x/(A + e^x), so
 *   int (1 - n_c) dx = ln(A + e^x),   int J/J0 dx = (e^s/A)(x - ln(A + e^x)). */
static void exact_bleach(const lce_params *p, double s, double *nc, double *J, double J0)
{
    int n_z = p->n_z;
    double dz = p->h / n_z, A = expm1(s);
    for (int j = 0; j < n_z; j++) {
        double x1 = (p->h - (j + 1) * dz) / p->d, x2 = (p->h - j * dz) / p->d; /* from top */
        double l1 = log(A + exp(x1)), l2 = log(A + exp(x2));
        nc[j] = 1.0 - (l1 - l2) / (x1 - x2);
        if (J) J[j] = J0 * (exp(s) / A) * ((x2 - l2) - (x1 - l1)) / (x2 - x1);
    }
}

static double order(double e1, double e2) { return log(e1 / e2) / log(2.0); }

START_TEST(test_bleach_exact)
{
    /* n_c: the update is exact in z (U at the interfaces is the cumulative sum of the
     * layer averages, and U obeys dU/dt = -Gamma J0 (1 - e^{-U}) pointwise) and in t
     * (e^U - 1 scales by e^{-Gamma J0 dt}): round-off at any dz, dt.  J: the layer average
     * assumes n_c constant within the layer, so it is second order in dz (the interface
     * values are exact). */
    const int nzs[3] = {4, 16, 64};
    const int Ns[3] = {1, 7, 100};
    double J0 = 400.0, t_end = 5.0, eJ[3];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            lce_params p = base(nzs[a]);
            light_t L = {J0, 0.0, 0.0, 1};
            lce_photo *ph = run(&p, &L, t_end, Ns[b]);
            double ex[64], exJ[64];
            exact_bleach(&p, p.Gamma * J0 * t_end, ex, exJ, J0);
            double err = 0.0, errJ = 0.0;
            for (int j = 0; j < p.n_z; j++) {
                err = fmax(err, fabs(ph->nc[j] - ex[j]));
                errJ = fmax(errJ, fabs(ph->J[j] - exJ[j]) / J0);
            }
            ck_assert_msg(err <= 1e-13, "n_z %d N %d: err %.3g", nzs[a], Ns[b], err);
            if (b == 1) eJ[a] = errJ;
            lce_photo_free(ph);
        }
    for (int a = 0; a < 2; a++)
        ck_assert_msg(order(eJ[a], eJ[a + 1]) / 2.0 >= 1.9, "J dz order %.3f",
                      order(eJ[a], eJ[a + 1]) / 2.0);
    ck_assert_msg(eJ[1] <= 1e-4, "J error at n_z = 16: %g", eJ[1]);
    fprintf(stderr, "bleach: J rel err n_z 4/16/64: %.3g %.3g %.3g\n", eJ[0], eJ[1], eJ[2]);
}
END_TEST

START_TEST(test_bleach_order_dt)
{
    /* Time-varying entering intensity (theta = w t): the exact solution is the bleaching
     * profile at fluence s = Gamma Jbar sin(w t)/w; the scheme's only error is the
     * trapezoid on int J0 dt, second order in dt. */
    lce_params p = base(16);
    light_t L = {1000.0, 1.2, 0.0, 0};
    double t_end = 1.0, s = p.Gamma * L.Jbar * sin(L.w * t_end) / L.w;
    double ex[16], e[4];
    exact_bleach(&p, s, ex, NULL, 0.0);
    for (int r = 0; r < 4; r++) {
        lce_photo *ph = run(&p, &L, t_end, 10 << r);
        e[r] = 0.0;
        for (int j = 0; j < 16; j++) e[r] = fmax(e[r], fabs(ph->nc[j] - ex[j]));
        lce_photo_free(ph);
    }
    for (int r = 0; r < 3; r++)
        ck_assert_msg(order(e[r], e[r + 1]) >= 1.9, "dt order %.3f (%g %g)", order(e[r], e[r + 1]),
                      e[r], e[r + 1]);
    ck_assert_msg(e[1] <= 1.2e-4, "error at dt = 0.05: %g", e[1]);
    fprintf(stderr, "bleach, theta = w t: max err dt = 0.1/2^r: %.3g %.3g %.3g %.3g\n", e[0], e[1],
            e[2], e[3]);
}
END_TEST

START_TEST(test_face_flip_order)
{
    /* Lit face flips in the middle of a step (theta crosses pi/2): half of the exposure
     * from each face; still second order in dt against a fine reference. */
    lce_params p = base(16);
    light_t L = {1000.0, 1.0, PI / 2 - 0.537, 0};     /* flip at t = 0.537 */
    double t_end = 1.0, e[4];
    lce_photo *ref = run(&p, &L, t_end, 20480);
    for (int r = 0; r < 4; r++) {
        lce_photo *ph = run(&p, &L, t_end, 10 << r);
        e[r] = 0.0;
        for (int j = 0; j < 16; j++) e[r] = fmax(e[r], fabs(ph->nc[j] - ref->nc[j]));
        lce_photo_free(ph);
    }
    for (int r = 0; r < 3; r++)
        ck_assert_msg(order(e[r], e[r + 1]) >= 1.9, "flip dt order %.3f (%g %g)",
                      order(e[r], e[r + 1]), e[r], e[r + 1]);
    fprintf(stderr, "face flip: max err dt = 0.1/2^r: %.3g %.3g %.3g %.3g\n", e[0], e[1], e[2], e[3]);
    /* both faces were lit: n_c is not monotone through the thickness */
    ck_assert(ref->nc[0] > ref->nc[4] && ref->nc[15] > ref->nc[11]);
    lce_photo_free(ref);
}
END_TEST

START_TEST(test_conservation)
{
    /* Photons: sum_j dn_c dz = Gamma d int (J_in - J_out) dt, with the exact outgoing
     * flux int J_out dt = (1/Gamma) ln((e^s + e^X - 1)/e^X), X = h/d.  Energy: the heat
     * source integrates to zeta d int (J_in - J_out) dt. */
    lce_params p = base(16);
    double J0 = 400.0, t_end = 3.0, dz = p.h / 16;
    int N = 30;
    lce_photo *ph = lce_photo_alloc(&p, 1, NULL);
    double Q = 0.0;
    signed char f = 1;
    for (int n = 0; n < N; n++) {
        ck_assert_int_eq(lce_photo_step(ph, t_end / N, &J0, &f, &J0, &f), LCE_OK);
        for (int j = 0; j < 16; j++) Q += ph->H[j] * dz * (t_end / N);
        lce_photo_accept(ph);
    }
    double s = p.Gamma * J0 * t_end, X = p.h / p.d;
    double absorbed = J0 * t_end - log((exp(s) + expm1(X)) / exp(X)) / p.Gamma;  /* [J/m^2] */
    double dn = 0.0;
    for (int j = 0; j < 16; j++) dn += ph->nc[j] * dz;
    ck_assert_double_eq_tol(dn / (p.Gamma * p.d * absorbed), 1.0, 1e-13);
    ck_assert_double_eq_tol(Q / (p.zeta * p.d * absorbed), 1.0, 1e-12);
    lce_photo_free(ph);
}
END_TEST

START_TEST(test_mirror)
{
    /* Light from below gives the mirror image of light from above, bit for bit. */
    for (int decay = 0; decay <= 1; decay++) {
        lce_params p = base(16);
        p.decay = decay;
        p.tau = 5.0;
        p.U_minus_Delta = 1e5;
        light_t top = {700.0, 0.7, 0.1, 1}, bot = {700.0, 0.7, 0.1, -1};
        lce_photo *a = run(&p, &top, 2.0, 17), *b = run(&p, &bot, 2.0, 17);
        for (int j = 0; j < 16; j++) {
            ck_assert_double_eq(a->nc[j], b->nc[15 - j]);
            ck_assert_double_eq(a->J[j], b->J[15 - j]);
            ck_assert_double_eq(a->H[j], b->H[15 - j]);
        }
        ck_assert(a->nc[15] > a->nc[0]);    /* lit face bleaches first */
        lce_photo_free(a);
        lce_photo_free(b);
    }
}
END_TEST

/* Exact steady state with decay: 1 - n = 1/(1 + G tau J), dJ/dx = -J/(d (1 + G tau J)),
 * so x/d = ln(J0/J) + G tau (J0 - J), and int n dx = G tau d (J_in - J_out) per layer. */
static double steady_J(double J0, double gt, double x)
{
    double J = J0 * exp(-x);
    for (int it = 0; it < 100; it++) {
        double f = log(J0 / J) + gt * (J0 - J) - x, df = -1.0 / J - gt;
        double Jn = J - f / df;
        if (Jn <= 0) Jn = 0.5 * J;
        if (fabs(Jn - J) <= 1e-15 * J) { J = Jn; break; }
        J = Jn;
    }
    return J;
}

START_TEST(test_decay_steady)
{
    /* The discrete steady state is EXACT for layer averages: with a_j = (dz/d)(1 - n_j) and
     * n_j = G tau Jl_j/(1 + G tau Jl_j), Jl_j = (J_in - J_out)/a_j, one gets
     * n_j dz = G tau d (J_in - J_out) and ln(J_in/J_out) + G tau (J_in - J_out) = dz/d,
     * the two exact relations above.  So assert round-off at every n_z. */
    const double J0 = 400.0;
    for (int r = 0; r < 4; r++) {
        int n_z = 4 << r;
        lce_params p = base(n_z);
        p.decay = 1;
        p.tau = 10.0;                                   /* Gamma J0 tau = 4 */
        p.U_minus_Delta = 3e7;                          /* indirect heating 0.24 of direct */
        light_t L = {J0, 0.0, 0.0, 1};
        lce_photo *ph = run(&p, &L, 2000.0, 400);
        double gt = p.Gamma * p.tau, dz = p.h / n_z, e = 0.0, eH = 0.0;
        for (int j = 0; j < n_z; j++) {
            /* locally n_c = Gamma J/(Gamma J + 1/tau), J the layer's own intensity */
            double gj = p.Gamma * ph->J[j];
            ck_assert_double_eq_tol(ph->nc[j], gj / (gj + 1.0 / p.tau), 1e-12);
            /* the steady heat balance of eq. (4): every photon absorbed makes a cis that
             * relaxes back, n_c/tau = Gamma n_t J, so the indirect heating (U - Delta)
             * n_c/tau is (U - Delta) Gamma n_t J and H = (zeta + (U - Delta) Gamma) n_t J,
             * with <n_t J> = (1 - n_c) J in a layer of uniform n_c; also at the step's end */
            double want = (p.zeta + p.U_minus_Delta * p.Gamma) * (1.0 - ph->nc[j]) * ph->J[j];
            eH = fmax(eH, fmax(fabs(ph->H[j] - want), fabs(ph->H1[j] - want)) / want);
            double x1 = (p.h - (j + 1) * dz) / p.d, x2 = (p.h - j * dz) / p.d;
            double ex = gt * p.d * (steady_J(J0, gt, x1) - steady_J(J0, gt, x2)) / dz;
            e = fmax(e, fabs(ph->nc[j] - ex));
        }
        ck_assert_msg(e <= 1e-12, "n_z = %d: steady error %g", n_z, e);
        if (r == 3) fprintf(stderr, "decay steady state, n_z = %d: n_c %.2e, heat source vs "
                            "(zeta + (U - Delta) Gamma) n_t J %.2e (relative)\n", n_z, e, eH);
        ck_assert_msg(eH <= 1e-12, "n_z = %d: steady heat source error %g", n_z, eH);
        ck_assert(ph->nc[n_z - 1] > 0.7 && ph->nc[0] < ph->nc[n_z - 1]);
        lce_photo_free(ph);
    }
}
END_TEST

START_TEST(test_decay_order_dt)
{
    /* decay on, time-varying intensity, without (phase -0.9) and with (phase -0.3, flip at
     * t = 1.87) a flip of the lit face: order in dt against a fine reference. */
    const double phase[2] = {-0.9, -0.3};
    for (int c = 0; c < 2; c++) {
        lce_params p = base(16);
        p.decay = 1;
        p.tau = 2.0;
        p.U_minus_Delta = 2e5;
        light_t L = {1000.0, 1.0, phase[c], 0};
        double t_end = 2.0, e[4], eH[4];
        lce_photo *ref = run(&p, &L, t_end, 10240);
        for (int r = 0; r < 4; r++) {
            lce_photo *ph = run(&p, &L, t_end, 10 << r);
            e[r] = eH[r] = 0.0;
            for (int j = 0; j < 16; j++) {
                e[r] = fmax(e[r], fabs(ph->nc[j] - ref->nc[j]));
                /* the source at t_end (H1): H itself is the mean over the last step, whose
                 * window differs with dt */
                eH[r] = fmax(eH[r], fabs(ph->H1[j] - ref->H1[j]) / (p.zeta * L.Jbar));
            }
            lce_photo_free(ph);
        }
        fprintf(stderr, "decay on, phase %g: n_c err dt = 0.2/2^r: %.3g %.3g %.3g %.3g; heat source "
                "(of zeta J) %.3g %.3g %.3g %.3g\n", phase[c], e[0], e[1], e[2], e[3], eH[0], eH[1],
                eH[2], eH[3]);
        for (int r = 0; r < 3; r++) {
            ck_assert_msg(order(e[r], e[r + 1]) >= 1.9, "decay dt order %.3f (%g %g)",
                          order(e[r], e[r + 1]), e[r], e[r + 1]);
            ck_assert_msg(order(eH[r], eH[r + 1]) >= 1.9, "decay heat source dt order %.3f (%g %g)",
                          order(eH[r], eH[r + 1]), eH[r], eH[r + 1]);
        }
        ck_assert_msg(e[2] <= 1e-4, "dt = 0.05: n_c error %g", e[2]);
        lce_photo_free(ref);
    }
}
END_TEST

START_TEST(test_no_light_gamma0)
{
    lce_params p = base(8);
    double dz = p.h / 8, J0 = 400.0, zero = 0.0;
    signed char f = 1;
    /* no light: nothing changes, no heat */
    lce_photo *ph = lce_photo_alloc(&p, 1, NULL);
    ph->nc0[3] = 0.25;
    ck_assert_int_eq(lce_photo_step(ph, 0.1, &zero, &f, &zero, &f), LCE_OK);
    for (int j = 0; j < 8; j++) {
        ck_assert_double_eq(ph->nc[j], j == 3 ? 0.25 : 0.0);
        ck_assert_double_eq(ph->H[j], 0.0);
        ck_assert_double_eq(ph->J[j], 0.0);
    }
    lce_photo_free(ph);
    /* Gamma = 0: n_c frozen, H = zeta d (J_in - J_out)/dz of the fixed profile (n_c = 0) */
    p.Gamma = 0.0;
    ph = lce_photo_alloc(&p, 1, NULL);
    ck_assert_int_eq(lce_photo_step(ph, 0.1, &J0, &f, &J0, &f), LCE_OK);
    for (int j = 0; j < 8; j++) {
        double x1 = (p.h - (j + 1) * dz) / p.d, x2 = (p.h - j * dz) / p.d;
        ck_assert_double_eq(ph->nc[j], 0.0);
        ck_assert_double_eq_tol(ph->H[j] / (p.zeta * J0), p.d * (exp(-x2) - exp(-x1)) / -dz, 1e-14);
        ck_assert_double_eq_tol(ph->J[j] / J0, (exp(-x2) - exp(-x1)) / (x1 - x2), 1e-14);
    }
    lce_photo_free(ph);
}
END_TEST

START_TEST(test_cache_and_errors)
{
    /* Writing nc0 directly (not through accept) must give the same step as a fresh run. */
    lce_params p = base(16);
    light_t L = {400.0, 0.0, 0.0, 1};
    lce_photo *a = run(&p, &L, 3.0, 5);
    lce_photo *b = lce_photo_alloc(&p, 1, NULL);
    memcpy(b->nc0, a->nc0, 16 * sizeof(double));
    double J = 400.0;
    signed char f = 1;
    ck_assert_int_eq(lce_photo_step(a, 0.3, &J, &f, &J, &f), LCE_OK);
    ck_assert_int_eq(lce_photo_step(b, 0.3, &J, &f, &J, &f), LCE_OK);
    for (int j = 0; j < 16; j++) ck_assert_double_eq_tol(a->nc[j], b->nc[j], 1e-15);
    /* repeated calls restart from nc0 */
    double keep[16];
    memcpy(keep, a->nc, sizeof keep);
    ck_assert_int_eq(lce_photo_step(a, 0.3, &J, &f, &J, &f), LCE_OK);
    for (int j = 0; j < 16; j++) ck_assert_double_eq(a->nc[j], keep[j]);
    /* NaN in, LCE_ENAN out; bad sizes */
    double bad = NAN;
    ck_assert_int_eq(lce_photo_step(a, 0.3, &bad, &f, &bad, &f), LCE_ENAN);
    double inf = INFINITY;
    ck_assert_int_eq(lce_photo_step(a, 0.3, &inf, &f, &inf, &f), LCE_ENAN);
    ck_assert_int_eq(lce_photo_step(a, -1.0, &J, &f, &J, &f), LCE_EARG);
    ck_assert_ptr_null(lce_photo_alloc(&p, 0, NULL));
    lce_photo_free(a);
    lce_photo_free(b);
    lce_photo_free(NULL);
}
END_TEST

START_TEST(test_strain)
{
    lce_params p = base(8);
    p.T_0 = 296.0;
    int n_z = 8;
    double h = p.h, dz = h / n_z, nc[16], T[16], eb[2], ks[2];
    for (int j = 0; j < n_z; j++) {
        double z = -h / 2 + (j + 0.5) * dz;
        nc[j] = 0.5;                    /* section 0: uniform n_c, uniform T */
        T[j] = 300.0;
        nc[n_z + j] = 0.3 + 1e4 * z;    /* section 1: linear n_c and T in z */
        T[n_z + j] = 296.0 + 2e5 * z;
    }
    /* linear profiles: the slope-corrected moment is exact, <z^2> = h^2/12 (the midpoint
     * rule alone would give h^2/12 (1 - 1/n_z^2)) */
    double mz2 = h * h / 12.0;
    lce_photo_strain(&p, 2, n_z, nc, T, eb, ks);
    ck_assert_double_eq_tol(eb[0], -p.C_ch * 0.5 - p.C_th * 4.0, 1e-15);
    ck_assert_double_eq_tol(ks[0], 0.0, 1e-9);
    ck_assert_double_eq_tol(eb[1], -p.C_ch * 0.3, 1e-15);
    ck_assert_double_eq_tol(ks[1], 12.0 / (h * h) * (p.C_ch * 1e4 + p.C_th * 2e5) * mz2, 1e-9);
    p.effects = LCE_FX_CHEMICAL;
    lce_photo_strain(&p, 2, n_z, nc, NULL, eb, ks);
    ck_assert_double_eq_tol(eb[0], -p.C_ch * 0.5, 1e-15);
    ck_assert_double_eq_tol(ks[1], 12.0 / (h * h) * p.C_ch * 1e4 * mz2, 1e-9);
    p.effects = LCE_FX_THERMAL;
    lce_photo_strain(&p, 2, n_z, nc, T, eb, ks);
    ck_assert_double_eq_tol(eb[0], -p.C_th * 4.0, 1e-15);
    ck_assert_double_eq_tol(ks[1], 12.0 / (h * h) * p.C_th * 2e5 * mz2, 1e-9);
    /* quartic n_c(z): layer averages exact, the moment by parts + Gregory's rule is exact
     * (F of degree 5) at n_z = 4..8 */
    for (int nz = 4; nz <= 8; nz++) {
        const double c[5] = {0.4, 3e4, -2e9, 5e13, 3e18};   /* n(z) = sum c_k z^k, z in [-h/2, h/2] */
        double dzz = h / nz, m_ex = 0.0, nq[8];
        for (int k = 0; k < 5; k++)   /* int z n dz = sum c_k z^(k+2)/(k+2) */
            m_ex += c[k] * (pow(h / 2, k + 2) - pow(-h / 2, k + 2)) / (k + 2);
        for (int j = 0; j < nz; j++) {
            double za = -h / 2 + j * dzz, zb = za + dzz, avg = 0.0;
            for (int k = 0; k < 5; k++) avg += c[k] * (pow(zb, k + 1) - pow(za, k + 1)) / (k + 1);
            nq[j] = avg / dzz;
        }
        lce_params pq = p;
        pq.n_z = nz;
        pq.effects = LCE_FX_CHEMICAL;
        lce_photo_strain(&pq, 1, nz, nq, NULL, eb, ks);
        double ks_ex = 12.0 / (h * h * h) * p.C_ch * m_ex;   /* (A/I)<-z eps>, eps = -C_ch n */
        ck_assert_msg(fabs(ks[0] - ks_ex) <= 1e-12 * fabs(ks_ex), "n_z %d: quartic moment %.17g vs %.17g",
                      nz, ks[0], ks_ex);
    }
    /* top-lit bleaching contracts the top: spontaneous curvature > 0 (toward the light) */
    p.effects = LCE_FX_CHEMICAL;
    light_t L = {400.0, 0.0, 0.0, 1};
    lce_photo *ph = run(&p, &L, 1.0, 4);
    lce_photo_strain(&p, 1, n_z, ph->nc, NULL, eb, ks);
    ck_assert(ks[0] > 0.0 && eb[0] < 0.0);
    lce_photo_free(ph);
}
END_TEST

START_TEST(test_strain_moment_accuracy)
{
    /* kappa_s of the exact bleaching profile (layer averages exact) against the exact
     * first moment (composite Simpson, 20000 panels, error ~1e-16): relative error at
     * n_z = 4, 8, 16, 32 and the observed order (Gregory's rule: ~6; the plain midpoint
     * moment is off by ~1/n_z^2). */
    const double svals[3] = {0.05, 0.4, 2.0};
    for (int c = 0; c < 3; c++) {
        double s = svals[c], e[4];
        for (int r = 0; r < 4; r++) {
            lce_params p = base(4 << r);
            p.effects = LCE_FX_CHEMICAL;
            double nc[32], eb, ks;
            exact_bleach(&p, s, nc, NULL, 0.0);
            lce_photo_strain(&p, 1, p.n_z, nc, NULL, &eb, &ks);
            int M = 20000;
            double h = p.h, A = expm1(s), q = 0.0;
            for (int k = 0; k <= M; k++) {
                double z = -h / 2 + k * h / M, x = (h / 2 - z) / p.d;
                double n = 1.0 - exp(x) / (A + exp(x));
                q += (k == 0 || k == M ? 1 : (k % 2 ? 4 : 2)) * z * p.C_ch * n;
            }
            q *= h / M / 3.0;
            double ex = 12.0 / (h * h * h) * q;
            e[r] = fabs(ks - ex) / fabs(ex);
        }
        fprintf(stderr, "kappa_s of bleaching profile, s = %g: rel err n_z 4/8/16/32: %.2e %.2e %.2e "
                "%.2e, orders %.2f %.2f %.2f\n", s, e[0], e[1], e[2], e[3], log2(e[0] / e[1]),
                log2(e[1] / e[2]), log2(e[2] / e[3]));
        ck_assert_msg(e[0] <= 3e-5, "s %g: kappa_s rel err %g at n_z = 4", s, e[0]);
        ck_assert_msg(e[1] <= 1e-6, "s %g: kappa_s rel err %g at n_z = 8", s, e[1]);
        ck_assert_msg(log2(e[1] / e[2]) >= 5.0 && log2(e[2] / e[3]) >= 5.0, "s %g: order", s);
    }
}
END_TEST

START_TEST(test_nz_warnings)
{
    /* the scenes' own n_z say nothing; h/d = 25 at n_z = 6 says the model's number and the
     * n_z that meets 1e-4 with a factor 2 to spare; too few layers are said as such */
    const char *scenes[] = {"data/photostress.scene", "data/bend.scene", "data/oscill.scene"};
    char err[512];
    for (int i = 0; i < 3; i++) {
        lce_params p;
        lce_params_defaults(&p);
        ck_assert_int_eq(lce_params_read_file(&p, scenes[i], err, sizeof err), LCE_OK);
        lce_warnings w;
        lce_warn_init(&w);
        lce_photo_warnings(&p, &w);
        ck_assert_msg(w.n == 0, "%s: %s", scenes[i], w.msg[0]);
        fprintf(stderr, "%s: n_z = %d, model error %.2e, n_z needed for 1e-4: %d\n", scenes[i], p.n_z,
                lce_photo_nz_error(&p, p.n_z), lce_photo_nz_needed(&p, 1e-4));
    }
    lce_params p = base(6);
    p.h = 200e-6;
    lce_warnings w;
    lce_warn_init(&w);
    lce_photo_warnings(&p, &w);
    ck_assert_int_eq(w.n, 1);
    ck_assert_str_eq(w.msg[0], "n_z = 6 is coarse for h/d = 25 (layers of dz/d = 4.2 for a bleaching "
                               "front of width ~d): expect ~1e-02 relative error in the spontaneous "
                               "curvature; set n_z >= 22");
    ck_assert_double_eq_tol(lce_photo_nz_error(&p, 6), 9.1e-3 * pow(25.0, 2.55) * pow(6.0, -4.38), 1e-15);
    ck_assert_int_eq(lce_photo_nz_needed(&p, 1e-4), 22);
    ck_assert_double_le(2.0 * lce_photo_nz_error(&p, 22), 1e-4);
    ck_assert_double_gt(2.0 * lce_photo_nz_error(&p, 21), 1e-4);
    p.effects = LCE_FX_THERMAL;                 /* n_c does not enter eq. (1) */
    lce_warn_init(&w);
    lce_photo_warnings(&p, &w);
    ck_assert_int_eq(w.n, 0);
    const int few[2] = {1, 3};
    for (int k = 0; k < 2; k++) {
        p = base(few[k]);
        lce_warn_init(&w);
        lce_photo_warnings(&p, &w);
        ck_assert_int_eq(w.n, 1);
        ck_assert_ptr_nonnull(strstr(w.msg[0], few[k] == 1 ? "no through-thickness gradient" : "too few layers"));
        ck_assert_ptr_nonnull(strstr(w.msg[0], "set n_z >= 4"));
    }
}
END_TEST

static Suite *photo_suite(void)
{
    Suite *s = suite_create("photochem");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, test_bleach_exact);
    tcase_add_test(tc, test_bleach_order_dt);
    tcase_add_test(tc, test_face_flip_order);
    tcase_add_test(tc, test_conservation);
    tcase_add_test(tc, test_mirror);
    tcase_add_test(tc, test_decay_steady);
    tcase_add_test(tc, test_nz_warnings);
    tcase_add_test(tc, test_decay_order_dt);
    tcase_add_test(tc, test_no_light_gamma0);
    tcase_add_test(tc, test_cache_and_errors);
    tcase_add_test(tc, test_strain);
    tcase_add_test(tc, test_strain_moment_accuracy);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(photo_suite());
}
