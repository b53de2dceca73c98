/* test_tip.c -- tip mass and dead tip load (rod.c, rod_static.c, rod_ec.c):
 *   - the exact inextensible elastica of a cantilever under a vertical tip load P,
 *     computed here by a converged shooting on theta'' = k cos(theta), theta(0) = 0,
 *     theta'(1) = 0, k = P L^2/EI (RK4), against the quasi-static rod for k = 1..10:
 *     tip u/L, w/L within 1e-5, with the observed order in n_s;
 *   - the first frequency of a cantilever with a tip mass M from the exact frequency
 *     equation 1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b) = 0 (mu = M/(rho A
 *     L), omega = b^2 sqrt(EI/(rho A L^4))), within 1e-3 for mu = 0.5, 1, 2, from the
 *     linearized rod (util_rod) and from a time run;
 *   - the closed forms step aside for a tip load; gravity on the tip mass. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_error.h"
#include "util_check.h"
#include "util_rod.h"
#include "util_scene.h"

#define PI 3.14159265358979323846

/* theta'' = k cos theta on [0, 1] from theta(0) = 0, theta'(0) = g by RK4 (m steps):
 * theta'(1) into *d1, the tip (x, y) into tip[]. */
static void shoot(double k, double g, int m, double *d1, double *tip)
{
    double y[4] = {0.0, g, 0.0, 0.0}, h = 1.0 / m;   /* theta, theta', x, y */
    for (int i = 0; i < m; i++) {
        double k1[4], k2[4], k3[4], k4[4], z[4];
#define RHS(o, s) do { o[0] = s[1]; o[1] = k * cos(s[0]); o[2] = cos(s[0]); o[3] = sin(s[0]); } while (0)
        RHS(k1, y);
        for (int j = 0; j < 4; j++) z[j] = y[j] + 0.5 * h * k1[j];
        RHS(k2, z);
        for (int j = 0; j < 4; j++) z[j] = y[j] + 0.5 * h * k2[j];
        RHS(k3, z);
        for (int j = 0; j < 4; j++) z[j] = y[j] + h * k3[j];
        RHS(k4, z);
#undef RHS
        for (int j = 0; j < 4; j++) y[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
    *d1 = y[1];
    tip[0] = y[2];
    tip[1] = y[3];
}

/* The elastica's tip (x, y)/L under the downward tip load k = P L^2/EI: bisection on
 * theta'(0) in [-2k, 0] until theta'(1) = 0 (theta'(1) increases with theta'(0)). */
static void elastica(double k, int m, double *tip)
{
    double lo = -2.0 * k, hi = 0.0, f, t[2];
    for (int it = 0; it < 200 && hi - lo > 1e-15 * k; it++) {
        const double g = 0.5 * (lo + hi);
        shoot(k, g, m, &f, t);
        if (f > 0) hi = g; else lo = g;
    }
    shoot(k, 0.5 * (lo + hi), m, &f, tip);
    ck_assert_double_le(fabs(f), 1e-12 * k);
}

START_TEST(test_elastica_tip_load)
{
    /* h = 2 um keeps the axial strain P/EA = k h^2/(12 L^2) below 1.4e-7 (it shifts the
     * tip by about that); the shooting is converged (m = 2000 vs 4000: < 1e-13).  The
     * quasi-static rod on a uniform mesh, load from straight in one step (the dead load is
     * ramped by the load increments when Newton needs them). */
    static const double KS[4] = {1.0, 3.0, 6.0, 10.0};
    static const int NS[3] = {100, 200, 400};
    double worst = 0.0;
    for (int c = 0; c < 4; c++) {
        double ex[2], ex2[2];
        elastica(KS[c], 4000, ex);
        elastica(KS[c], 2000, ex2);
        ck_assert_double_le(hypot(ex[0] - ex2[0], ex[1] - ex2[1]), 1e-13);
        double err[3];
        for (int m = 0; m < 3; m++) {
            lce_params p;
            lce_params_defaults(&p);
            p.bc = LCE_BC_CLAMPED_FREE;
            p.h = 2e-6;
            p.tip_force_y = -KS[c] * p.E * lce_inertia(&p) / (p.L * p.L);
            const int n = NS[m];
            double *S = malloc(sizeof(double) * (n + 1)), *z = calloc((size_t)n, sizeof(double));
            ck_assert(S && z);
            rod_mesh(S, n, p.L, 1.0);
            lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
            ck_assert_ptr_nonnull(r);
            ck_assert_str_eq(r->method, "quasi-static-newton");
            ck_assert_int_eq(lce_rod_step(r, 0.0, z, z), LCE_OK);
            const double u = 1.0 - r->x[n] / p.L, w = -r->y[n] / p.L;
            err[m] = fmax(fabs(u - (1.0 - ex[0])), fabs(w + ex[1]));
            if (m == 2) {
                fprintf(stderr, "elastica k = P L^2/EI = %g: exact u/L %.9f w/L %.9f; rod n_s = %d: %.9f %.9f "
                        "(error %.2e; n_s = 100, 200: %.2e %.2e, order %.2f %.2f; load increments %d)\n",
                        KS[c], 1.0 - ex[0], -ex[1], n, u, w, err[2], err[0], err[1], log2(err[0] / err[1]),
                        log2(err[1] / err[2]), r->load_substeps);
                worst = fmax(worst, err[2]);
            }
            lce_rod_free(r);
            free(S);
            free(z);
        }
        ck_assert_double_le(err[2], 1e-5);
        ck_assert_double_ge(log2(err[0] / err[1]), 1.9);
        ck_assert_double_ge(log2(err[1] / err[2]), 1.9);
    }
    fprintf(stderr, "elastica: worst tip error %.2e L at n_s = 400\n", worst);
}
END_TEST

/* The first root b of the tip-mass cantilever's frequency equation (bisection). */
static double tipmass_root(double mu)
{
    double a = 0.5, b = 1.875105;
    for (int it = 0; it < 200; it++) {
        const double c = 0.5 * (a + b);
        const double fa = 1 + cos(a) * cosh(a) + mu * a * (cos(a) * sinh(a) - sin(a) * cosh(a));
        const double fc = 1 + cos(c) * cosh(c) + mu * c * (cos(c) * sinh(c) - sin(c) * cosh(c));
        if ((fa < 0) == (fc < 0)) a = c; else b = c;
    }
    return 0.5 * (a + b);
}

START_TEST(test_tip_mass_frequency)
{
    /* mu = 0 must give beta L = 1.8751; the rod's discrete first frequency (its own mass
     * matrix, the tip mass on the last node's translations: rod_modes) within 1e-3, and
     * the period of a small release from that mode (dt = T/200) likewise. */
    ck_assert_double_le(fabs(tipmass_root(0.0) - 1.87510407), 1e-7);
    static const double MU[3] = {0.5, 1.0, 2.0};
    const int n = 60, N = 5 * n + 3;
    double S[61], om[1], *sh = malloc(sizeof(double) * N), z[60] = {0};
    double *y = malloc(sizeof(double) * 2001);
    ck_assert(sh && y);
    for (int c = 0; c < 3; c++) {
        lce_params p;
        lce_params_defaults(&p);
        p.bc = LCE_BC_CLAMPED_FREE;
        p.inertia = 1;
        p.tip_mass = MU[c] * p.rho * lce_area(&p) * p.L;
        rod_mesh(S, n, p.L, 1.0);
        rod_modes(&p, S, n, 1, 0, om, sh);
        const double b = tipmass_root(MU[c]);
        const double w = b * b * sqrt(p.E * lce_inertia(&p) / (p.rho * lce_area(&p) * pow(p.L, 4)));
        /* time run: release from the mode, 10 periods at T/200 */
        lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
        ck_assert_ptr_nonnull(r);
        rod_set_mode(r, sh, 1e-5);
        const double dt = 2 * PI / om[0] / 200;
        y[0] = r->y[n];
        for (int k = 1; k <= 2000; k++) {
            ck_assert_int_eq(lce_rod_step(r, dt, z, z), LCE_OK);
            lce_rod_accept(r);
            y[k] = r->y[n];
        }
        double sig, wt;
        fit_decay(y, 2001, dt, 0.0, &sig, &wt);
        /* the trapezoid lengthens the period by (w dt)^2/12 */
        const double wt_c = wt * (1 + pow(om[0] * dt, 2) / 12);
        fprintf(stderr, "tip mass mu = %.1f: exact b = %.7f, omega %.6g; linearized rod %.6g (%.2e); "
                "time run %.6g (%.2e; trapezoid's (w dt)^2/12 removed: %.2e)\n", MU[c], b, w, om[0],
                om[0] / w - 1, wt, wt / w - 1, wt_c / w - 1);
        ck_assert_double_le(fabs(om[0] / w - 1), 1e-3);
        ck_assert_double_le(fabs(wt / w - 1), 1e-3);
        lce_rod_free(r);
    }
    free(sh);
    free(y);
}
END_TEST

START_TEST(test_tip_terms_statics)
{
    /* A tip load takes the closed form's place (f != 0); a tip mass under small gravity
     * deflects the tip by q L^4/(8 EI) + M g L^3/(3 EI) (linear theory; the nonlinear
     * correction is O((w/L)^2) ~ 1e-8 here); with clamped-clamped both do nothing. */
    lce_params p;
    lce_params_defaults(&p);
    p.bc = LCE_BC_CLAMPED_FREE;
    const int n = 160;
    double S[161], z[160] = {0};
    rod_mesh(S, n, p.L, 1.0);
    lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
    ck_assert_str_eq(r->method, "quasi-static-exact-f0");
    lce_rod_free(r);
    p.tip_force_x = 1e-9;
    r = lce_rod_alloc(&p, S, n, NULL);
    ck_assert_str_eq(r->method, "quasi-static-newton");
    ck_assert_int_eq(lce_rod_set_method(r, LCE_ROD_EXACT_CF), LCE_EARG);
    lce_rod_free(r);
    p.tip_force_x = 0.0;
    p.gravity = 0.01;
    p.tip_mass = 0.7 * p.rho * lce_area(&p) * p.L;
    r = lce_rod_alloc(&p, S, n, NULL);
    ck_assert_int_eq(lce_rod_step(r, 0.0, z, z), LCE_OK);
    const double EI = p.E * lce_inertia(&p), q = p.rho * lce_area(&p) * p.gravity;
    const double lin = q * pow(p.L, 4) / (8 * EI) + p.tip_mass * p.gravity * pow(p.L, 3) / (3 * EI);
    const double rel = -r->y[n] / lin - 1;
    fprintf(stderr, "gravity with tip mass (mu 0.7, n_s = %d): tip deflection / linear theory - 1 = %.2e "
            "(w/L %.2e; 80 elements: -2.58e-5, second order)\n", n, rel, lin / p.L);
    ck_assert_double_le(fabs(rel), 1.5e-5);
    lce_rod_free(r);
    p.bc = LCE_BC_CLAMPED_CLAMPED;
    p.tip_force_y = 1.0;
    r = lce_rod_alloc(&p, S, n, NULL);
    ck_assert_int_eq(lce_rod_step(r, 0.0, z, z), LCE_OK);
    ck_assert_double_le(fabs(r->y[n]), 1e-15);
    lce_rod_free(r);
}
END_TEST

static Suite *tip_suite(void)
{
    Suite *s = suite_create("tip");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_elastica_tip_load);
    tcase_add_test(tc, test_tip_mass_frequency);
    tcase_add_test(tc, test_tip_terms_statics);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(tip_suite());
}
