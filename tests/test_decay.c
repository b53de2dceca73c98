/* test_decay.c -- decay = off's bound (split_decay.c) against what decay = on actually
 * changes on the same discretization: the bound holds (>= the measured change) and is not
 * far above it; the warning comes exactly where the bound exceeds the target. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "split.h"
#include "util_check.h"
#include "util_scene.h"

static table_t HA, HB;

/* Run data/SCENE.scene with the settings (NULL-terminated) and decay = on|off into a
 * scratch directory; its history into h; the solver kept (free it). */
static lce_split *run_hist(const char *scene, const char *const *sets, const char *decay, table_t *h)
{
    lce_params p;
    load(&p, scene);
    for (int i = 0; sets && sets[i]; i++) set(&p, sets[i]);
    set(&p, decay);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    read_table(tmpdir, "history", h);
    rm_tmp();
    return s;
}

static int warned(const lce_split *s)
{
    const lce_warnings *w = lce_split_warnings(s);
    int hit = 0;
    for (int i = 0; i < w->n; i++)
        if (strstr(w->msg[i], "decay = off drops") && strstr(w->msg[i], "set decay = on")) hit = 1;
    return hit;
}

/* decay = off's change against decay = on: the free tip's largest distance over the run
 * in L, or clamped-clamped the stress history's largest difference over |final stress|;
 * the bound, and whether it warned. */
static void measure(const char *scene, const char *const *sets, double *actual, double *bound, int *warn)
{
    lce_split *off = run_hist(scene, sets, "decay=off", &HA);
    lce_split *on = run_hist(scene, sets, "decay=on", &HB);
    const lce_params *p = lce_split_params(off);
    ck_assert_int_eq(HA.n, HB.n);
    const int cx = table_col(&HA, "tip_x"), cy = table_col(&HA, "tip_y"), cs = table_col(&HA, "stress");
    double m = 0.0;
    for (int i = 0; i < HA.n; i++) {
        ck_assert(HA.v[i][0] == HB.v[i][0]);
        if (p->bc == LCE_BC_CLAMPED_CLAMPED) m = fmax(m, fabs(HA.v[i][cs] - HB.v[i][cs]));
        else m = fmax(m, hypot(HA.v[i][cx] - HB.v[i][cx], HA.v[i][cy] - HB.v[i][cy]) / p->L);
    }
    if (p->bc == LCE_BC_CLAMPED_CLAMPED) m /= fabs(HB.v[HB.n - 1][cs]);
    double target;
    *bound = lce_split_decay_bound(off, NULL, NULL, &target);
    *actual = m;
    *warn = warned(off);
    ck_assert_int_eq(warned(on), 0);
    fprintf(stderr, "decay = off, %s %s: bound %.3e, measured %.3e (ratio %.2f), target %g, %s\n", scene,
            sets && sets[0] ? sets[0] : "(defaults)", *bound, m, *bound / m, target,
            *warn ? "warned" : "silent");
    ck_assert_int_eq(*warn, *bound > target);
    lce_split_free(off);
    lce_split_free(on);
}

START_TEST(the_bound_holds_and_warns_where_it_exceeds_the_target)
{
    /* bend J = 40 (dim: a nearly uniform profile whose moment of |n_c| is far above its
     * curvature): measured 5.2e-4 L, bound 8.8e-4 L, so it warns (t_end/tau = 3e-3 only);
     * photostress J = 1000: measured 6.3e-4 of the stress, bound 7.9e-4, below the 1e-3
     * target: silent; bend effects = thermal: the heat part alone, 3.75e-6 L both */
    const char *const dim[] = {"J=40", NULL};
    const char *const bright[] = {"J=1000", NULL};
    const char *const th[] = {"effects=thermal", NULL};
    double a, b;
    int w;
    measure("bend", dim, &a, &b, &w);
    ck_assert_int_eq(w, 1);
    ck_assert_double_ge(b, a);
    ck_assert_double_le(b, 3.0 * a);
    ck_assert_double_ge(b, 2e-4);
    measure("photostress", bright, &a, &b, &w);
    ck_assert_int_eq(w, 0);
    ck_assert_double_ge(b, a);
    ck_assert_double_le(b, 2.0 * a);
    measure("bend", th, &a, &b, &w);
    ck_assert_int_eq(w, 0);
    ck_assert_double_ge(b, a);
    ck_assert_double_le(b, 2.0 * a);
}
END_TEST

START_TEST(no_bound_with_decay_on)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "decay=on");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    double c = 1, h = 1, t = 1;
    ck_assert(lce_split_decay_bound(s, &c, &h, &t) == 0.0 && c == 0.0 && h == 0.0 && t == 0.0);
    lce_split_free(s);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("decay");
    TCase *tc = tcase_create("decay = off");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, the_bound_holds_and_warns_where_it_exceeds_the_target);
    tcase_add_test(tc, no_bound_with_decay_on);
    suite_add_tcase(su, tc);
    return check_run(su);
}
