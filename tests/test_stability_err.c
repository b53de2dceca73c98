/* test_stability_err.c -- the analysis' discretization from tol and the error it states
 * (issue 21 item 1), and what it says of the points it cannot analyse (issue 22).
 *
 * The independent answer for a critical value: the same crossing solved here, by
 * lce_stab_find itself, on 32 and 64 uniform elements, extrapolated at second order (the
 * order is measured: the three meshes 16, 32, 64 give a ratio of differences near 4).
 * Against it, at the default tol on two scenes (oscill at alpha = 1.2 with relaxation
 * and damping; oscill_sustained):
 *   - the value printed (Richardson from n_s and n_s/2) is within its stated error;
 *   - the stated error is the fine solve's actual error (within 25 %: it is an
 *     estimate of that error, not a loose bound);
 *   - both are at most 1e-3 relative (the target 10 tol), for the frequency too;
 *   - the choice is 32 elements: 16 err by more than 1e-3 (the reference says so).
 * Grazing: alpha = 1.5708 gives exact pi/2's answer; 9.6e-5 off it is not taken as
 * pi/2; at alpha = 1.507 the points skipped are exactly those whose steady state ends at
 * grazing (each analysed alone), and their range is named.  A single analysis: the
 * leading eigenvalue's stated error against 64 elements extrapolated. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "stability_impl.h"
#include "util_check.h"
#include "util_scene.h"

static lce_stab_find_result res, ref;

static void variant(lce_params *p, const char *scene)
{
    load(p, scene);
    if (!strcmp(scene, "oscill")) {
        set(p, "alpha=1.2");
        set(p, "decay=on");
        set(p, "tau=1");
        set(p, "damping=0.5");
    }
}

/* The first crossing of p (as given: n_s, mesh) in [lo, hi] on 3 grid points. */
static void crossing(const lce_params *p, double lo, double hi, double *J, double *f)
{
    lce_stab_find_opts o;
    char err[1024];
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = lo;
    o.hi = hi;
    o.points = 3;
    ck_assert_msg(lce_stab_find(p, &o, &ref, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(ref.n_cross, 1);
    ck_assert_int_eq(ref.crit_refined[0], 1);
    *J = ref.crit[0];
    *f = ref.crit_freq[0];
}

static void check_scene(const char *scene, double lo, double hi)
{
    static lce_params p, pa, q;
    char chosen[1024], err[1024];
    int grow;
    variant(&p, scene);
    ck_assert_int_eq(lce_stab_choose(&p, &pa, &grow, chosen, sizeof chosen), LCE_OK);
    fprintf(stderr, "%s: %s\n", scene, chosen);
    ck_assert_int_eq(grow, 1);
    ck_assert_double_eq(pa.mesh_grade, 1.0);
    ck_assert_int_eq(pa.n_s, 32);   /* the model's choice, before any growth */
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = lo;
    o.hi = hi;
    ck_assert_msg(lce_stab_find_err(&pa, &o, grow, LCE_STAB_TOL_FACTOR * pa.tol, &res, err, sizeof err) == LCE_OK,
                  "%s", err);
    ck_assert_int_eq(res.n_cross, 1);
    const double J = res.crit[0], eJ = res.crit_err[0], f = res.crit_freq[0], ef = res.crit_freq_err[0];
    /* the reference: 16, 32, 64 uniform elements, this scene's layers */
    double J16, f16, J32, f32, J64, f64;
    q = pa;
    q.n_s = 16;
    crossing(&q, 0.98 * J, 1.01 * J, &J16, &f16);
    q.n_s = 32;
    crossing(&q, 0.98 * J, 1.01 * J, &J32, &f32);
    q.n_s = 64;
    crossing(&q, 0.98 * J, 1.01 * J, &J64, &f64);
    const double ratio = (J32 - J16) / (J64 - J32), Jref = J64 + (J64 - J32) / 3.0, fref = f64 + (f64 - f32) / 3.0;
    fprintf(stderr, "%s: J_c %.6f +- %.3g on %d/%d (fine %.6f), f %.6f +- %.2g; reference 16/32/64: %.6f %.6f %.6f "
            "(ratio %.3f) -> %.6f, f %.6f\n", scene, J, eJ, res.crit_n_s[0], res.crit_n_s_coarse[0], res.crit_fine[0],
            f, ef, J16, J32, J64, ratio, Jref, fref);
    ck_assert_double_gt(ratio, 3.7);   /* second order, measured */
    ck_assert_double_lt(ratio, 4.3);
    /* the choice: 32, the fewest even elements within the target (16 are not) */
    ck_assert_int_eq(res.crit_n_s[0], 32);
    ck_assert_int_eq(res.crit_n_s_coarse[0], 16);
    ck_assert_double_gt(fabs(J16 - Jref), 1e-3 * Jref);
    /* the value printed within its stated error, both within the target */
    ck_assert_double_le(fabs(J - Jref), eJ);
    ck_assert_double_le(fabs(f - fref), ef);
    ck_assert_double_le(eJ, 1e-3 * Jref);
    ck_assert_double_le(ef, 1e-3 * fref);
    /* the stated error is the fine solve's own error (an estimate, not a loose bound) */
    const double actual = fabs(res.crit_fine[0] - Jref);
    ck_assert_double_gt(eJ, 0.8 * actual);
    ck_assert_double_lt(eJ, 1.25 * actual);
    ck_assert_double_eq_tol(res.crit_fine[0], J32, 1e-5 * J32);
}

START_TEST(test_oscill_error)
{
    check_scene("oscill", 300.0, 1500.0);
}
END_TEST

START_TEST(test_sustained_error)
{
    check_scene("oscill_sustained", 10.0, 1e5);
}
END_TEST

/* A crossing whose coarse estimate is above the target: n_s doubles until it is met
 * (oscill's second crossing, the second mode restabilizing: 1.8e-3 at 32/16). */
START_TEST(test_growth)
{
    static lce_params p, pa;
    char chosen[1024], err[1024];
    int grow;
    variant(&p, "oscill");
    ck_assert_int_eq(lce_stab_choose(&p, &pa, &grow, chosen, sizeof chosen), LCE_OK);
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = 9000.0;
    o.hi = 12000.0;
    o.points = 4;
    ck_assert_msg(lce_stab_find_err(&pa, &o, grow, 1e-3, &res, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(res.n_cross, 1);
    fprintf(stderr, "second crossing: %.3f +- %.3g on %d/%d, coarse %.3f fine %.3f\n", res.crit[0], res.crit_err[0],
            res.crit_n_s[0], res.crit_n_s_coarse[0], res.crit_coarse[0], res.crit_fine[0]);
    ck_assert_int_eq(res.crit_n_s[0], 64);
    ck_assert_double_le(res.crit_err[0], 1e-3 * res.crit[0]);
    ck_assert_int_eq(res.crit_n_s_coarse[0], 32);
    ck_assert_double_le(fabs(res.crit[0] - res.crit_fine[0]), res.crit_err[0] * (1.0 + 1e-12));
}
END_TEST

/* A single analysis: the leading eigenvalue on n_s and, tracked, on n_s/2 (the error
 * printed: Richardson's estimate of the n_s value's); against 64 elements extrapolated. */
static void leading(const lce_params *p, int ns, lce_stab_mode *md)
{
    static lce_params q;
    char err[1024];
    int rc;
    q = *p;
    q.n_s = ns;
    lce_stab *st = lce_stab_alloc(&q, &rc);
    ck_assert_ptr_nonnull(st);
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_stab_linearize(st, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(lce_stab_eigen(st, 1, 1), LCE_OK);
    *md = lce_stab_modes(st)[0];
    lce_stab_free(st);
}

START_TEST(test_leading_error)
{
    static lce_params p, pa;
    char chosen[1024];
    int grow;
    load(&p, "oscill_sustained");
    set(&p, "J=10000");
    ck_assert_int_eq(lce_stab_choose(&p, &pa, &grow, chosen, sizeof chosen), LCE_OK);
    ck_assert_int_eq(pa.n_s, 32);
    lce_stab_mode m32, m64;
    double re16, im16;
    leading(&pa, 32, &m32);
    ck_assert_int_eq(lce_stab_mode_coarse(&pa, &m32, &re16, &im16), LCE_OK);
    leading(&pa, 64, &m64);
    const double eps = fabs(m32.re - re16) / 3.0, eim = fabs(m32.im - im16) / 3.0;
    const double rref = m64.re + (m64.re - m32.re) / 3.0, iref = m64.im + (m64.im - m32.im) / 3.0;
    fprintf(stderr, "leading at J = 1e4: sigma %.6f (16: %.6f, 64: %.6f; stated +- %.2g, actual %.2g), "
            "omega %.5f (+- %.2g, actual %.2g)\n", m32.re, re16, m64.re, eps, fabs(m32.re - rref), m32.im, eim,
            fabs(m32.im - iref));
    ck_assert_double_gt(eps, 0.8 * fabs(m32.re - rref));
    ck_assert_double_lt(eps, 1.25 * fabs(m32.re - rref));
    ck_assert_double_gt(eim, 0.8 * fabs(m32.im - iref));
    ck_assert_double_lt(eim, 1.25 * fabs(m32.im - iref));
}
END_TEST

START_TEST(test_snap_alpha)
{
    static lce_params p, a, b;
    int grow;
    char chosen[1024], err[1024];
    load(&p, "oscill_sustained");
    a = p;
    a.alpha = 1.5708;
    ck_assert_int_eq(lce_stab_snap_alpha(&a), 1);
    ck_assert_double_eq(a.alpha, 3.14159265358979323846 / 2.0);
    a.alpha = 1.5707;   /* 9.6e-5 off: not pi/2 as rounded */
    ck_assert_int_eq(lce_stab_snap_alpha(&a), 0);
    ck_assert_double_eq(a.alpha, 1.5707);
    a.alpha = 1.5708 - 3.14159265358979323846;   /* -pi/2 as rounded */
    ck_assert_int_eq(lce_stab_snap_alpha(&a), 1);
    ck_assert_double_eq_tol(a.alpha, -3.14159265358979323846 / 2.0, 1e-15);
    /* --find at 1.5708 is the analysis at exact pi/2 */
    set(&p, "alpha=1.5708");
    set(&p, "n_s=16");
    ck_assert_int_eq(lce_stab_choose(&p, &a, &grow, chosen, sizeof chosen), LCE_OK);
    ck_assert_msg(strstr(chosen, "pi/2") != NULL, "%s", chosen);
    b = a;
    b.alpha = 3.14159265358979323846 / 2.0;
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = 2000.0;
    o.hi = 3500.0;
    o.points = 3;
    ck_assert_msg(lce_stab_find(&a, &o, &res, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(res.n_skipped, 0);
    ck_assert_int_eq(res.n_cross, 1);
    const double J1 = res.crit[0];
    ck_assert_msg(lce_stab_find(&b, &o, &res, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_double_eq(res.crit[0], J1);
    /* --find over alpha up to 1.5708: its last point is pi/2's (analysed) */
    load(&p, "oscill_sustained");
    set(&p, "n_s=16");
    set(&p, "J=3000");
    snprintf(o.key, sizeof o.key, "alpha");
    o.lo = 1.55;
    o.hi = 1.5708;
    ck_assert_msg(lce_stab_find(&p, &o, &res, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(res.path[res.n_path - 1].ok, 1);
}
END_TEST

/* alpha = 1.507: the skipped points are those whose equilibrium ends at grazing, named. */
START_TEST(test_skipped_named)
{
    static lce_params p, q;
    char err[2048], ranges[2048];
    load(&p, "oscill_sustained");
    set(&p, "alpha=1.507");
    set(&p, "n_s=16");
    set(&p, "mesh_grade=1");
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = 500.0;
    o.hi = 20000.0;
    o.all = 1;
    ck_assert_msg(lce_stab_find(&p, &o, &res, err, sizeof err) == LCE_OK, "%s", err);
    lce_stab_skipped_ranges(&res, "J", ranges, sizeof ranges);
    fprintf(stderr, "alpha 1.507: %d of %d grid points analysed; skipped: %s\n", res.n_grid_ok, res.n_grid, ranges);
    ck_assert_int_eq(res.n_grid, 16);
    /* each grid point analysed alone: skipped iff its steady state is refused */
    int n_refused = 0;
    double first = 0.0;
    for (int k = 0; k < res.n_path; k++) {
        char kv[64];
        q = p;
        snprintf(kv, sizeof kv, "J=%.17g", res.path[k].key);
        set(&q, kv);
        int rc;
        lce_stab *st = lce_stab_alloc(&q, &rc);
        ck_assert_ptr_nonnull(st);
        rc = lce_stab_steady(st, NULL, err, sizeof err);
        if (rc == LCE_OK) rc = lce_stab_linearize(st, err, sizeof err);
        lce_stab_free(st);
        ck_assert_msg((rc != LCE_OK) == !res.path[k].ok, "J = %g: alone rc %d, in --find ok %d", res.path[k].key, rc,
                      res.path[k].ok);
        if (rc != LCE_OK && !n_refused++) first = res.path[k].key;
    }
    ck_assert_int_gt(n_refused, 0);
    ck_assert_int_eq(n_refused, res.n_skipped);
    char want[128];
    snprintf(want, sizeof want, "J = %.6g .. 20000 (%d points)", first, n_refused);
    ck_assert_str_eq(ranges, want);
    /* the reason whole: it ends with the hint on pi/2 */
    const char *tail = "taken as pi/2)";
    ck_assert_msg(strlen(res.note) > strlen(tail) && !strcmp(res.note + strlen(res.note) - strlen(tail), tail),
                  "note cut: [%s]", res.note);
    /* a buffer too short for the list says so */
    char small[24];
    lce_stab_skipped_ranges(&res, "J", small, sizeof small);
    ck_assert_msg(!strcmp(small + strlen(small) - 3, "..."), "[%s]", small);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("stability_err");
    TCase *tc = tcase_create("err");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_oscill_error);
    tcase_add_test(tc, test_sustained_error);
    tcase_add_test(tc, test_growth);
    tcase_add_test(tc, test_leading_error);
    tcase_add_test(tc, test_snap_alpha);
    tcase_add_test(tc, test_skipped_named);
    suite_add_tcase(s, tc);
    return check_run(s);
}
