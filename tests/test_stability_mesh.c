/* test_stability_mesh.c -- the stability analysis' eigenvalues on fine meshes: the dark
 * cantilever's first frequency against the exact Euler-Bernoulli value,
 * (1.8751^2/(2 pi)) sqrt(E I/(rho A L^4)) with the rotary inertia's first-order shift
 * -(I/2A) int phi'^2 / int phi^2 (the discrete model carries the lumped rotary inertia),
 * at n_s = 32, 64, 128 uniform: observed order 2 from the three meshes, and the error
 * against the linear-theta element's 0.12/n_s^2 (docs/accuracy.md).  Round-off must stay
 * well below that error: before the pencil and the node-frame null space
 * (docs/stability.md) the first frequency scattered by 1e-4 relative past 50 elements.
 * The damping rates on the finest mesh: -eta omega_0^2/(2E) (Kelvin-Voigt) and
 * -c (1 - eps)/2 (viscous, eps the rotary share of the kinetic energy). */
#include <check.h>
#include <math.h>
#include <stdio.h>

#include "stability_impl.h"
#include "util_check.h"
#include "util_scene.h"
#include "util_stab.h"

#define PI 3.14159265358979323846
#define BL1 1.8751040687119611   /* beta_1 L of the clamped-free beam */

/* int_0^1 phi'^2 / int_0^1 phi^2 of the cantilever's first mode (Simpson, 2000 panels:
 * 1e-13), in units of 1/L^2. */
static double mode1_slope_ratio(void)
{
    const double b = BL1, s = (cosh(b) + cos(b)) / (sinh(b) + sin(b));
    const int n = 2000;
    double a1 = 0.0, a0 = 0.0;
    for (int i = 0; i <= n; i++) {
        const double x = (double)i / n, w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        const double ph = cosh(b * x) - cos(b * x) - s * (sinh(b * x) - sin(b * x));
        const double dp = b * (sinh(b * x) + sin(b * x) - s * (cosh(b * x) - cos(b * x)));
        a1 += w * dp * dp;
        a0 += w * ph * ph;
    }
    return a1 / a0;
}

/* oscill_sustained in the dark on n_s uniform elements, one layer; n_c relaxes in 1 ms
 * (its eigenvalues -1/tau out of the way of the first bending mode's). */
static lce_stab *dark(lce_params *p, int ns, const char *eta, const char *damping)
{
    char kv[32], err[1024];
    int rc;
    load(p, "oscill_sustained");
    set(p, "J=0");
    set(p, "tau=1e-3");
    set(p, "n_z=1");
    set(p, "mesh_grade=1");
    set(p, eta);
    set(p, damping);
    snprintf(kv, sizeof kv, "n_s=%d", ns);
    set(p, kv);
    lce_stab *st = lce_stab_alloc(p, &rc);
    ck_assert_msg(st != NULL, "alloc: %s", lce_strerror(rc));
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_stab_linearize(st, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(lce_stab_eigen(st, 0, 4), LCE_OK);
    return st;
}

START_TEST(test_dark_first_frequency_fine)
{
    /* Kelvin-Voigt eta alone (the scene's 1.7e4 Pa s): C = (eta/E) K on the straight dark
     * beam, so |lambda_1| = omega_0 exactly and sigma_1 = -eta omega_0^2/(2E), the
     * leading eigenvalue (the least damped mode). */
    const int ns[3] = {32, 64, 128};
    double f[3], e[3], er[3], w128 = 0.0, esig = 0.0;
    int mode[3];
    lce_params p;
    for (int m = 0; m < 3; m++) {
        lce_stab *st = dark(&p, ns[m], "eta=1.7e4", "damping=0");
        const double I = lce_inertia(&p), A = lce_area(&p);
        const double w_eb = BL1 * BL1 * sqrt(p.E * I / (p.rho * A * pow(p.L, 4)));
        const double w_r = w_eb * (1.0 - 0.5 * (I / A) / (p.L * p.L) * mode1_slope_ratio());
        const lce_stab_mode *md = &st->modes[0];
        const double w0 = hypot(md->re, md->im), sig = -p.eta * w0 * w0 / (2.0 * p.E);
        f[m] = w0;
        e[m] = w0 / w_eb - 1.0;
        er[m] = w0 / w_r - 1.0;
        const double es = fabs(md->re / sig - 1.0);
        fprintf(stderr, "dark, eta, uniform n_s = %d: |lambda_1| %.12g rad/s (%.9f Hz), against "
                "Euler-Bernoulli %.3e, with rotary inertia %.3e (n_s^2 x %.5f); sigma %.10g, "
                "-eta omega_0^2/(2E) %.10g (rel. %.2e)\n", ns[m], w0, w0 / (2.0 * PI), e[m], er[m],
                ns[m] * ns[m] * er[m], md->re, sig, es);
        mode[m] = md->rod_mode;
        esig = fmax(esig, es);
        if (m == 2) w128 = w0;
        lce_stab_free(st);
    }
    const double order3 = log((f[0] - f[1]) / (f[1] - f[2])) / log(2.0);
    const double o1 = log(er[0] / er[1]) / log(2.0), o2 = log(er[1] / er[2]) / log(2.0);
    fprintf(stderr, "dark, first frequency: observed order %.4f (three meshes), %.4f, %.4f (pairs, "
            "against the rotary-inertia value); n_s = 128 error / (0.117/n_s^2) = %.3f\n", order3, o1,
            o2, e[2] / (0.117 / (128.0 * 128.0)));
    ck_assert_double_gt(order3, 1.9);
    ck_assert_double_lt(order3, 2.1);
    ck_assert_double_gt(o1, 1.98);
    ck_assert_double_lt(o1, 2.02);
    ck_assert_double_gt(o2, 1.98);
    ck_assert_double_lt(o2, 2.02);
    ck_assert_double_gt(e[2] / (0.117 / (128.0 * 128.0)), 0.8);
    ck_assert_double_lt(e[2] / (0.117 / (128.0 * 128.0)), 1.2);
    /* the constant settles as the next term's 1/n_s^4 does (changes 1.0e-4, 3e-5); the
     * null space's EA/dS round-off (docs/stability.md) left it 7e-4 apart */
    const double c1 = er[1] * ns[1] * ns[1] - er[0] * ns[0] * ns[0], c2 = er[2] * ns[2] * ns[2] - er[1] * ns[1] * ns[1];
    fprintf(stderr, "dark, first frequency: n_s^2 x error changes by %.2e, %.2e\n", c1, c2);
    ck_assert_double_lt(fabs(c1), 2e-4);
    ck_assert_double_lt(fabs(c2), 1e-4);
    ck_assert_double_lt(esig, 2e-7);
    for (int m = 0; m < 3; m++) ck_assert_int_eq(mode[m], 1);   /* the leading one: bending mode 1 */
    /* viscous c = 20 1/s alone on the finest mesh: sigma_1 = -c (1 - eps_1)/2 and
     * omega_1^2 = omega_0^2 - c^2 (1 - eps_1)^2/4 to first order in c, omega_0 the
     * undamped one; the rotary modes (eps ~ 1) are barely damped and lead, so mode 1 by
     * tracking from dgeev's value (lce_stab_track: what --find does) */
    lce_stab *st = dark(&p, 128, "eta=0", "damping=0");
    int nw;
    const double w_0 = lce_stab_rod_omega(st, &nw)[0];
    lce_stab_mode m0, mc;
    const lce_stab_mode *md = stab_near(st, w_0);
    ck_assert_int_eq(lce_stab_track(st, md->re + 1e-4, md->im + 1e-4, &m0), LCE_OK);
    lce_stab_free(st);
    const double c = 20.0;
    st = dark(&p, 128, "eta=0", "damping=20");
    const double eps = stab_rotary_share(st, 0), ce = c * (1.0 - eps);
    md = stab_near(st, w_0);
    ck_assert_int_eq(lce_stab_track(st, md->re + 1e-4, md->im + 1e-4, &mc), LCE_OK);
    const double es = fabs(mc.re + 0.5 * ce) / (0.5 * c);
    const double eo = fabs(mc.im * mc.im - (m0.im * m0.im - 0.25 * ce * ce)) / (0.25 * c * c);
    fprintf(stderr, "dark, c = %g, n_s = 128, mode 1: sigma %.12g, -c (1 - eps)/2 = %.12g (eps %.3e): "
            "rel. %.2e of c/2; omega %.12g, omega^2 - (omega_0^2 - c^2 (1-eps)^2/4): rel. %.2e of "
            "c^2/4 (omega_0 %.12g; Kelvin-Voigt's |lambda| %.12g, rel. %.2e)\n", c, mc.re, -0.5 * ce, eps,
            es, mc.im, eo, m0.im, w128, w128 / m0.im - 1.0);
    ck_assert_double_lt(fabs(m0.re), 1e-9 * m0.im);
    ck_assert_double_lt(es, 1e-8);
    ck_assert_double_lt(eo, 2e-5);
    ck_assert_double_lt(fabs(w128 / m0.im - 1.0), 2e-7);
    lce_stab_free(st);
}
END_TEST

Suite *stability_mesh_suite(void);
Suite *stability_mesh_suite(void)
{
    Suite *s = suite_create("stability_mesh");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);   /* ~3 s of CPU; the wall clock of a loaded machine */
    tcase_add_test(tc, test_dark_first_frequency_fine);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(stability_mesh_suite());
}
