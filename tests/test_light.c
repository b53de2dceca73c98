/* test_light.c -- pulse timing and the surface-intensity convention of docs/keys.md
 * (eqs. 14-15: c = cos(theta + alpha), top lit for c >= 0, bottom for c < 0). */
#include <check.h>
#include <math.h>
#include <stdlib.h>

#include "light.h"
#include "util_check.h"

static const double PI = 3.14159265358979323846;

static lce_params pulsed_params(void)
{
    lce_params p;
    lce_params_defaults(&p);
    p.J = 400.0;
    p.pulse_on = 0.2;
    p.pulse_off = 1.0;
    return p;
}

START_TEST(test_steady)
{
    lce_params p;
    lce_params_defaults(&p);
    p.J = 1000.0;
    ck_assert_double_eq(lce_light_jbar(&p, 0.0), 1000.0);
    ck_assert_double_eq(lce_light_jbar(&p, 123.4), 1000.0);
    ck_assert(isinf(lce_light_next_switch(&p, 0.0)));
    ck_assert(isinf(lce_light_next_switch(&p, 1e6)));
}
END_TEST

START_TEST(test_pulse_jbar)
{
    lce_params p = pulsed_params();
    /* on during [kP, kP + 0.2), P = 1.2 */
    ck_assert_double_eq(lce_light_jbar(&p, 0.0), 400.0);
    ck_assert_double_eq(lce_light_jbar(&p, 0.1), 400.0);
    ck_assert_double_eq(lce_light_jbar(&p, 0.2), 0.0);   /* half-open: off at 0.2 */
    ck_assert_double_eq(lce_light_jbar(&p, 0.7), 0.0);
    ck_assert_double_eq(lce_light_jbar(&p, 1.2), 400.0);
    ck_assert_double_eq(lce_light_jbar(&p, 1.3), 400.0);
    ck_assert_double_eq(lce_light_jbar(&p, 1.41), 0.0);
    ck_assert_double_eq(lce_light_jbar(&p, 149.05), 0.0);  /* 124 P + 0.25 */
    ck_assert_double_eq(lce_light_jbar(&p, 148.85), 400.0); /* 124 P + 0.05 */
}
END_TEST

START_TEST(test_pulse_switches)
{
    lce_params p = pulsed_params();
    ck_assert_double_eq_tol(lce_light_next_switch(&p, 0.0), 0.2, 1e-15);
    ck_assert_double_eq_tol(lce_light_next_switch(&p, 0.1), 0.2, 1e-15);
    ck_assert_double_eq_tol(lce_light_next_switch(&p, 0.2), 1.2, 1e-15);
    ck_assert_double_eq_tol(lce_light_next_switch(&p, 1.2), 1.4, 1e-15);
    /* Walk 2e4 switches (to t = 1.2e4 s): strictly increasing, never t itself, spacing
     * alternating 0.2 / 1.0, each the same bits as the direct formula, and the light at
     * every interval's midpoint alternating on/off. */
    const double P = p.pulse_on + p.pulse_off;
    double t = 0.0;
    for (int k = 0; k < 20000; k++) {
        double s = lce_light_next_switch(&p, t);
        ck_assert(s > t);
        double want = (k % 2 == 0) ? (k / 2) * P + p.pulse_on : (k / 2 + 1) * P;
        ck_assert_double_eq(s, want);
        ck_assert_double_eq_tol(s - t, (k % 2 == 0) ? 0.2 : 1.0, 1e-10);
        ck_assert_double_eq(lce_light_jbar(&p, 0.5 * (t + s)), (k % 2 == 0) ? 400.0 : 0.0);
        /* a clock a few ulps short of the switch must not get a 1e-16 s step */
        double s2 = lce_light_next_switch(&p, nextafter(nextafter(s, 0.0), 0.0));
        ck_assert(s2 == s || s2 > s + 0.1);
        t = s;
    }
    /* just after a switch the next one is the following switch */
    ck_assert_double_eq_tol(lce_light_next_switch(&p, 0.2 + 1e-9), 1.2, 1e-15);
}
END_TEST

START_TEST(test_surface_top_bottom)
{
    lce_params p;
    lce_params_defaults(&p);
    double jbar = 400.0;
    double S[5] = {0.0, 1e-3, 2e-3, 3e-3, 5e-3};
    double th[5] = {0.0, 0.3, -0.3, PI, PI / 2 + 0.1};
    double Js[5];
    signed char f[5];
    double lit[5];
    for (int i = 0; i < 5; i++) lit[i] = lce_light_lit_fraction(&p, S[i], S[i]);
    lce_light_surface(&p, jbar, 5, lit, th, Js, f);
    ck_assert_int_eq(f[0], 1);
    ck_assert_double_eq_tol(Js[0], 400.0, 1e-12);
    ck_assert_int_eq(f[1], 1);
    ck_assert_double_eq_tol(Js[1], 400.0 * cos(0.3), 1e-12);
    ck_assert_int_eq(f[2], 1);
    ck_assert_double_eq_tol(Js[2], 400.0 * cos(0.3), 1e-12);
    ck_assert_int_eq(f[3], -1);                           /* upside down: bottom lit */
    ck_assert_double_eq_tol(Js[3], 400.0, 1e-12);
    ck_assert_int_eq(f[4], -1);
    ck_assert_double_eq_tol(Js[4], 400.0 * sin(0.1), 1e-12);
    for (int i = 0; i < 5; i++) ck_assert(Js[i] >= 0.0);
}
END_TEST

START_TEST(test_surface_from_right)
{
    /* alpha = pi/2: light from the right.  Beam bent down (theta < 0): the top face
     * turns toward the light, c = cos(theta + pi/2) = -sin(theta) > 0.  Bent up: bottom. */
    lce_params p;
    lce_params_defaults(&p);
    p.alpha = PI / 2;
    double S[3] = {1e-3, 2e-3, 3e-3}, th[3] = {-0.05, 0.05, 0.0};
    double Js[3];
    signed char f[3];
    double lit[3];
    for (int i = 0; i < 3; i++) lit[i] = lce_light_lit_fraction(&p, S[i], S[i]);
    lce_light_surface(&p, 1e4, 3, lit, th, Js, f);
    ck_assert_int_eq(f[0], 1);
    ck_assert_double_eq_tol(Js[0], 1e4 * sin(0.05), 1e-9);
    ck_assert_int_eq(f[1], -1);
    ck_assert_double_eq_tol(Js[1], 1e4 * sin(0.05), 1e-9);
    ck_assert(Js[2] < 1e-9);            /* grazing: |cos(pi/2)| ~ 6e-17 */
}
END_TEST

START_TEST(test_surface_lit_interval)
{
    lce_params p;
    lce_params_defaults(&p);
    p.lit_from = 0.45;
    p.lit_to = 0.60;
    double L = p.L;
    double S[6] = {0.0, 0.449 * L, 0.45 * L, 0.5 * L, 0.60 * L, 0.601 * L};
    double th[6] = {0};
    double Js[6];
    signed char f[6];
    double lit[6];
    for (int i = 0; i < 6; i++) lit[i] = lce_light_lit_fraction(&p, S[i], S[i]);
    lce_light_surface(&p, 400.0, 6, lit, th, Js, f);
    double want[6] = {0, 0, 400, 400, 400, 0};
    for (int i = 0; i < 6; i++) ck_assert_double_eq_tol(Js[i], want[i], 1e-12);
    /* intervals: fully inside, outside, straddling an edge, containing the whole lit part */
    ck_assert_double_eq(lce_light_lit_fraction(&p, 0.45 * L, 0.60 * L), 1.0);
    ck_assert_double_eq(lce_light_lit_fraction(&p, 0.0, 0.45 * L), 0.0);
    ck_assert_double_eq_tol(lce_light_lit_fraction(&p, 0.40 * L, 0.50 * L), 0.5, 1e-9);
    ck_assert_double_eq_tol(lce_light_lit_fraction(&p, 0.0, L), 0.15, 1e-9);
}
END_TEST

static Suite *light_suite(void)
{
    Suite *s = suite_create("light");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_steady);
    tcase_add_test(tc, test_pulse_jbar);
    tcase_add_test(tc, test_pulse_switches);
    tcase_add_test(tc, test_surface_top_bottom);
    tcase_add_test(tc, test_surface_from_right);
    tcase_add_test(tc, test_surface_lit_interval);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(light_suite());
}
