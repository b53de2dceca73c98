/* test_split.c -- the coupled scenes at coarse resolution (issue 5 checks): physics they
 * must show, the order of the coupled scheme in time, converged defaults, failure
 * handling, and that the time loop does not allocate. */
#include <check.h>
#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "light.h"
#include "split.h"
#include "util_check.h"
#include "util_scene.h"

/* ---- photostress: saturation stress ------------------------------------------------ */

START_TEST(photostress_saturates_at_predicted_stress)
{
    /* Once n_c = 1 through the lit part and T = T_env the beam is straight again and
     * N is uniform: sum_e dS_e eps_e = 0 with eps_e = eps_bar_e + N/(EA) gives
     * N = -EA <eps_bar>_S = EA C_ch (lit_to - lit_from): stress = E C_ch (lit_to - lit_from). */
    lce_params p;
    load(&p, "photostress");
    set(&p, "decay=off");   /* the exact bleaching solution below has no relaxation */
    set(&p, "n_s=20");
    set(&p, "n_z=8");
    set(&p, "t_end=150");
    /* drive it to full saturation quickly: steady light, then dark to cool down */
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    double sigma = s->rod->fx[0] / lce_area(&p);
    double predicted = p.E * p.C_ch * (p.lit_to - p.lit_from);
    /* the exact photobleaching solution says how far from n_c = 1 the lit part still is
     * at t_end: mean(1 - n_c) = ln((e^s + e^x - 1)/e^s)/x, x = h/d, s = Gamma J t_on */
    double t_on = 0.0;
    for (double t = 0; t < p.t_end; t += p.pulse_on + p.pulse_off) t_on += fmin(p.pulse_on, p.t_end - t);
    double sx = p.Gamma * p.J * t_on, x = p.h / p.d;
    double unbleached = log((exp(sx) + exp(x) - 1) / exp(sx)) / x;
    ck_assert_double_le(unbleached, 1e-3);
    ck_assert_msg(fabs(sigma - predicted) <= 1e-3 * predicted, "stress %.6g vs predicted %.6g", sigma,
                  predicted);
    /* every clamp reads the same force: the rod is in equilibrium */
    ck_assert_double_eq_tol(s->rod->fx[p.n_s - 1], s->rod->fx[0], 1e-9 * fabs(s->rod->fx[0]));
    ck_assert(exists(tmpdir, "history.tsv") && !exists(tmpdir, "history.partial.tsv"));
    rm_tmp();
    lce_split_free(s);
}
END_TEST

/* ---- bend --------------------------------------------------------------------------- */

typedef struct { double max_rot, max_tipy, t_max; } bend_stats;

static void bend_probe(const lce_split *s, void *ctx)
{
    bend_stats *b = ctx;
    double rot = fabs(s->rod->theta[s->n_s]);
    if (rot > b->max_rot) b->max_rot = rot;
    if (s->rod->y[s->n_s] > b->max_tipy) { b->max_tipy = s->rod->y[s->n_s]; b->t_max = s->t; }
}

static bend_stats run_bend(lce_params *p, const char *effects, double t_end, lce_split **keep)
{
    load(p, "bend");
    set(p, "n_s=16");
    set(p, "n_z=8");
    set(p, "dt=0.1");
    set(p, "adapt=off");
    char kv[64];
    snprintf(kv, sizeof kv, "effects=%s", effects);
    set(p, kv);
    lce_split *s = lce_split_alloc(p, NULL);
    ck_assert_ptr_nonnull(s);
    bend_stats b = {0, -INFINITY, 0};
    ck_assert_int_eq(run_to(s, t_end, bend_probe, &b), LCE_OK);
    if (keep) *keep = s;
    else lce_split_free(s);
    return b;
}

START_TEST(bend_thermal_is_negligible_chemical_bends_and_returns)
{
    lce_split *sc = NULL;
    lce_params pc, pt;
    bend_stats chem = run_bend(&pc, "chemical", 30.0, &sc);
    bend_stats therm = run_bend(&pt, "thermal", 30.0, NULL);
    /* toward the light (up, +y), strongly, then back: n_c becomes uniform in z */
    ck_assert_double_gt(chem.max_tipy, 0.2 * sc->p->L);
    ck_assert_double_lt(chem.t_max, 15.0);
    double tip_end = fabs(sc->rod->theta[sc->n_s]);
    ck_assert_msg(tip_end < 0.1 * chem.max_rot, "tip angle at 30 s %.3g vs max %.3g", tip_end, chem.max_rot);
    /* T is uniform through the thin beam: thermal bending < 1% of chemical */
    ck_assert_msg(therm.max_rot < 0.01 * chem.max_rot, "thermal %.3g vs chemical %.3g", therm.max_rot,
                  chem.max_rot);
    lce_split_free(sc);
}
END_TEST

/* ---- coupled order in time ----------------------------------------------------------- */

static void tip_at(const char *scene, double dt, double t_end, const char *extra, double *xy)
{
    lce_params p;
    load(&p, scene);
    set(&p, "n_s=12");
    set(&p, "n_z=6");
    set(&p, "adapt=off");
    set(&p, "split_tol=1e-12");
    char kv[64];
    snprintf(kv, sizeof kv, "dt=%.17g", dt);
    set(&p, kv);
    if (extra) set(&p, extra);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(run_to(s, t_end, NULL, NULL), LCE_OK);
    xy[0] = s->rod->x[s->n_s];
    xy[1] = s->rod->y[s->n_s];
    lce_split_free(s);
}

START_TEST(coupled_scheme_is_second_order_in_time)
{
    /* bend with both effects over 3 s: tip position for dt, dt/2, dt/4, dt/8 */
    double xy[4][2], e[3];
    double dt0 = 0.2;
    for (int k = 0; k < 4; k++) tip_at("bend", dt0 / (1 << k), 3.0, NULL, xy[k]);
    for (int k = 0; k < 3; k++) e[k] = hypot(xy[k][0] - xy[k + 1][0], xy[k][1] - xy[k + 1][1]);
    double o1 = log2(e[0] / e[1]), o2 = log2(e[1] / e[2]);
    fprintf(stderr, "bend tip dt-differences %.3e %.3e %.3e, orders %.3f %.3f\n", e[0], e[1], e[2], o1, o2);
    ck_assert_double_gt(o1, 1.85);
    ck_assert_double_gt(o2, 1.85);
}
END_TEST

START_TEST(coupled_dynamic_is_second_order_in_time)
{
    /* oscill, straight start lit from above-right (alpha = 1.2), over 0.1 s, dt .. dt/8,
     * with the energy-conserving step (rho_inf = 1).  The switch-on excites the higher
     * bending modes (periods down to ~1e-4 s), which these steps do not resolve, so the
     * pointwise tip position is pre-asymptotic; the total energy, a smooth functional of
     * the whole motion, shows the order.  (With rho_inf < 1 those modes are damped within
     * a few steps whatever dt, so the energy is not smooth in dt; generalized-alpha's
     * order is test_galpha's.) */
    double E[4], d[3];
    double dt0 = 1e-3;
    for (int k = 0; k < 4; k++) {
        lce_params p;
        load(&p, "oscill");
        set(&p, "rho_inf=1");
        set(&p, "n_s=12");
        set(&p, "n_z=6");
        set(&p, "adapt=off");
        set(&p, "split_tol=1e-12");
        set(&p, "tip_angle0=0");
        set(&p, "alpha=1.2");
        char kv[64];
        snprintf(kv, sizeof kv, "dt=%.17g", dt0 / (1 << k));
        set(&p, kv);
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        ck_assert_int_eq(run_to(s, 0.1, NULL, NULL), LCE_OK);
        E[k] = s->rod->E_kin + s->rod->E_el + s->rod->E_grav;
        lce_split_free(s);
    }
    for (int k = 0; k < 3; k++) d[k] = fabs(E[k] - E[k + 1]);
    double o1 = log2(d[0] / d[1]), o2 = log2(d[1] / d[2]);
    fprintf(stderr, "oscill energy dt-differences %.3e %.3e %.3e (E = %.6e J), orders %.3f %.3f\n",
            d[0], d[1], d[2], E[3], o1, o2);
    ck_assert_double_gt(o1, 1.85);
    ck_assert_double_gt(o2, 1.85);
}
END_TEST

/* ---- oscill ---------------------------------------------------------------------------- */

typedef struct { double amp_early, amp_late, t_split, E_min, E_max; } osc_stats;

static void osc_probe(const lce_split *s, void *ctx)
{
    osc_stats *o = ctx;
    double y = fabs(s->rod->y[s->n_s]);
    if (s->t < o->t_split) { if (y > o->amp_early) o->amp_early = y; }
    else if (y > o->amp_late) o->amp_late = y;
    double E = s->rod->E_kin + s->rod->E_el + s->rod->E_grav;
    if (E < o->E_min) o->E_min = E;
    if (E > o->E_max) o->E_max = E;
}

static osc_stats run_osc(double J, double t_end, const char *rho)
{
    lce_params p;
    load(&p, "oscill");
    set(&p, rho);
    set(&p, "n_s=16");
    set(&p, "n_z=8");
    set(&p, "adapt=off");
    set(&p, "dt=5e-4");
    char kv[64];
    snprintf(kv, sizeof kv, "J=%.17g", J);
    set(&p, kv);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    osc_stats o = {0, 0, 0.2, INFINITY, -INFINITY};
    ck_assert_int_eq(run_to(s, t_end, osc_probe, &o), LCE_OK);
    lce_split_free(s);
    return o;
}

START_TEST(oscill_grows_with_light_not_without)
{
    osc_stats lit = run_osc(1e4, 1.0, "rho_inf=1");
    osc_stats dark = run_osc(0.0, 1.0, "rho_inf=1");
    osc_stats dga = run_osc(0.0, 1.0, "rho_inf=0.75");
    fprintf(stderr, "oscill amplitude: lit %.3e -> %.3e, dark %.3e -> %.3e; dark at rho_inf = 0.75: "
            "%.3e -> %.3e, energy %.4e .. %.4e J\n", lit.amp_early, lit.amp_late, dark.amp_early,
            dark.amp_late, dga.amp_early, dga.amp_late, dga.E_min, dga.E_max);
    /* with light: the tip amplitude grows several-fold within 1 s, and so does the energy */
    ck_assert_double_gt(lit.amp_late, 3.0 * lit.amp_early);
    ck_assert_double_gt(lit.E_max, 10.0 * lit.E_min);
    /* without: energy is conserved (no damping) and the amplitude does not grow; the tip
     * maximum beats by ~2% as the released arc's higher bending modes come and go */
    ck_assert_double_lt((dark.E_max - dark.E_min) / dark.E_max, 1e-8);
    ck_assert_double_lt(dark.amp_late, 1.05 * dark.amp_early);
    /* generalized-alpha: the release's unresolved modes are damped away (~18 % of the
     * arc's energy, most in the first steps), nothing grows */
    ck_assert_double_le(dga.E_max, dark.E_max * (1.0 + 1e-9));
    ck_assert_double_lt(dga.amp_late, dark.amp_early);
}
END_TEST

/* ---- failures --------------------------------------------------------------------------- */

START_TEST(failing_split_is_retried_then_reported_with_partial_output)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=8");
    set(&p, "n_z=4");
    set(&p, "split_max=1");     /* the staggered iteration can never confirm convergence */
    set(&p, "split_tol=1e-15");
    set(&p, "dt_min=1e-6");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    int rc = run_into(s, tmpdir, NULL);
    ck_assert_int_eq(rc, LCE_ESPLIT);
    ck_assert_ptr_nonnull(s->fail_stage);
    ck_assert_str_eq(s->fail_stage, "split iteration");
    ck_assert(s->st.rejected_steps >= 4);
    ck_assert(!exists(tmpdir, "history.tsv"));
    ck_assert(exists(tmpdir, "history.partial.tsv"));
    rm_tmp();
    lce_split_free(s);
}
END_TEST

START_TEST(interrupt_keeps_partial_output)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=8");
    set(&p, "n_z=4");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    volatile sig_atomic_t stop = 1;
    ck_assert_int_eq(run_into(s, tmpdir, &stop), LCE_EINTR);
    ck_assert(!exists(tmpdir, "history.tsv"));
    ck_assert(exists(tmpdir, "history.partial.tsv"));
    rm_tmp();
    lce_split_free(s);
}
END_TEST

/* ---- no allocation in the time loop ------------------------------------------------------ */

START_TEST(probe_angle_is_the_elements_own)
{
    /* The probe section sees the angle of the element's own interpolation: under the
     * order-4 closed form (bend) theta is quadratic within an element, so a probe put on a
     * Gauss section must see that section's angle theta_q (the linear rule between the
     * nodes was off by 3.7e-5 rad there at 3 s). */
    lce_params p;
    load(&p, "bend");
    char kv[64];
    const double xi0 = 0.5 - 0.5 / sqrt(3.0);
    snprintf(kv, sizeof kv, "probe_S=%.17g", xi0 / p.n_s);   /* mesh_grade = 1: element 0 */
    set(&p, kv);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_str_eq(s->rod->method, "quasi-static-exact-f0-order4");
    ck_assert_int_eq(run_to(s, 3.0, NULL, NULL), LCE_OK);
    const double probe = s->theta0[s->n_cs], sec = s->rod->theta_q[0];
    const double lin = (1.0 - s->probe_xi) * s->rod->theta[0] + s->probe_xi * s->rod->theta[1];
    fprintf(stderr, "probe on the first Gauss section at 3 s: theta %.15g, section %.15g (diff %.2e), "
            "linear rule %.2e off\n", probe, sec, fabs(probe - sec), fabs(lin - sec));
    ck_assert_double_le(fabs(probe - sec), 1e-12);
    ck_assert_double_gt(fabs(lin - sec), 1e-6);
    lce_split_free(s);
}
END_TEST

START_TEST(time_loop_does_not_allocate)
{
    const char *scenes[] = {"photostress", "bend", "oscill"};
    for (int k = 0; k < 3; k++) {
        lce_params p;
        load(&p, scenes[k]);
        set(&p, "n_s=10");
        set(&p, "n_z=6");
        set(&p, "adapt=off");
        set(&p, k == 2 ? "dt=5e-4" : "dt=0.05");
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        ck_assert_int_eq(run_to(s, 2 * p.dt, NULL, NULL), LCE_OK); /* warm up */
        struct mallinfo2 m0 = mallinfo2();
        ck_assert_int_eq(run_to(s, 50 * p.dt, NULL, NULL), LCE_OK);
        struct mallinfo2 m1 = mallinfo2();
        ck_assert_msg(m1.uordblks == m0.uordblks && m1.hblkhd == m0.hblkhd,
                      "%s: heap in use changed by %ld bytes over 48 steps", scenes[k],
                      (long)m1.uordblks - (long)m0.uordblks);
        lce_split_free(s);
    }
}
END_TEST

/* ---- the defaults are converged -------------------------------------------------------- */

typedef struct { int n; double t[4096], tipx[4096], tipy[4096], stress[4096], E[4096]; } hist_t;

static void read_history(const char *dir, hist_t *h)
{
    char path[512], line[4096];
    snprintf(path, sizeof path, "%s/history.tsv", dir);
    FILE *f = fopen(path, "r");
    ck_assert_ptr_nonnull(f);
    h->n = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        double v[9];
        ck_assert_int_eq(sscanf(line, "%lf %lf %lf %lf %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3],
                                &v[4], &v[5], &v[6], &v[7], &v[8]), 9);
        ck_assert_int_lt(h->n, 4096);
        h->t[h->n] = v[0]; h->tipx[h->n] = v[1]; h->tipy[h->n] = v[2];
        h->stress[h->n] = v[3]; h->E[h->n] = v[8];
        h->n++;
    }
    fclose(f);
}

/* Run `scene` at its defaults, or refined once (n_s, n_z doubled; dt, split_tol, rtol,
 * atol halved / divided by 10), with extra settings; read its history. */
static void run_defaults(const char *scene, int refine, const char *const *extra, hist_t *h)
{
    lce_params p;
    load(&p, scene);
    char kv[128];
    for (int i = 0; extra && extra[i]; i++) set(&p, extra[i]);
    if (refine) {
        snprintf(kv, sizeof kv, "n_s=%d", 2 * p.n_s); set(&p, kv);
        snprintf(kv, sizeof kv, "n_z=%d", 2 * p.n_z); set(&p, kv);
        snprintf(kv, sizeof kv, "dt=%.17g", 0.5 * p.dt); set(&p, kv);
        snprintf(kv, sizeof kv, "split_tol=%.17g", 0.1 * p.split_tol); set(&p, kv);
        snprintf(kv, sizeof kv, "rtol=%.17g", 0.1 * p.rtol); set(&p, kv);
        snprintf(kv, sizeof kv, "atol=%.17g", 0.1 * p.atol); set(&p, kv);
    }
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    read_history(tmpdir, h);
    rm_tmp();
    lce_split_free(s);
}

static hist_t H0, H1;

START_TEST(defaults_are_converged_bend)
{
    /* issue 6 target: the tip within 1e-4 L of the converged answer over the whole run */
    run_defaults("bend", 0, NULL, &H0);
    run_defaults("bend", 1, NULL, &H1);
    ck_assert_int_eq(H0.n, H1.n);
    double L = 5e-3, m = 0.0;
    for (int i = 0; i < H0.n; i++) {
        ck_assert_double_eq_tol(H0.t[i], H1.t[i], 1e-12);
        m = fmax(m, hypot(H0.tipx[i] - H1.tipx[i], H0.tipy[i] - H1.tipy[i]) / L);
    }
    fprintf(stderr, "bend defaults vs refined once: max tip difference %.3e L\n", m);
    ck_assert_double_lt(m, 1e-4);
}
END_TEST

START_TEST(defaults_are_converged_photostress)
{
    /* the stress history within 1e-3 of the saturation value at every time, and the
     * saturation stress itself to 1e-4 */
    run_defaults("photostress", 0, NULL, &H0);
    run_defaults("photostress", 1, NULL, &H1);
    ck_assert_int_eq(H0.n, H1.n);
    /* the history's stress column at t_end: tension, E C_ch (lit_to - lit_from) = 120 kPa
     * times the cis share the relaxation (decay = on) leaves in the periodic steady state:
     * bleached, the light passes the thickness undimmed, and Gamma J n_t balances n_c/tau
     * over a pulse period, <n_t> = 1/(tau Gamma J duty) = 1.5e-3 (duty 0.2/1.2): 119.82
     * kPa (an independent answer, and the sign of the column) */
    double sat = H1.stress[H1.n - 1], m = 0.0;
    lce_params pp;
    load(&pp, "photostress");
    const double duty = pp.pulse_on / (pp.pulse_on + pp.pulse_off);
    const double want = pp.E * pp.C_ch * (pp.lit_to - pp.lit_from) * (1.0 - 1.0 / (pp.tau * pp.Gamma * pp.J * duty));
    fprintf(stderr, "photostress saturation %.6g Pa, relaxed bleaching %.6g Pa: %.2e\n", sat, want, fabs(sat / want - 1.0));
    ck_assert_msg(fabs(sat / want - 1.0) <= 3e-4, "saturation stress %.6g Pa vs %.6g", sat, want);
    for (int i = 0; i < H0.n; i++) m = fmax(m, fabs(H0.stress[i] - H1.stress[i]) / fabs(sat));
    double es = fabs(H0.stress[H0.n - 1] - sat) / fabs(sat);
    fprintf(stderr, "photostress defaults vs refined once: history %.3e, saturation %.3e of saturation\n", m, es);
    ck_assert_double_lt(m, 1e-3);
    ck_assert_double_lt(es, 1e-4);
}
END_TEST

static void osc_measure(const hist_t *h, double t_from, double *freq, double *amp)
{
    int c = 0;
    double t0 = 0, t1 = 0, mx = -1, mn = 1;
    for (int i = 1; i < h->n; i++) {
        if (h->t[i] < t_from) continue;
        if (h->tipy[i - 1] < 0 && h->tipy[i] >= 0) {
            double tc = h->t[i - 1] - h->tipy[i - 1] * (h->t[i] - h->t[i - 1]) / (h->tipy[i] - h->tipy[i - 1]);
            if (!c) t0 = tc;
            t1 = tc;
            c++;
        }
        mx = fmax(mx, h->tipy[i]);
        mn = fmin(mn, h->tipy[i]);
    }
    *freq = (c - 1) / (t1 - t0);
    *amp = 0.5 * (mx - mn);
}

START_TEST(defaults_are_converged_oscill)
{
    /* the first 2 s (the growth): frequency within 1e-3, amplitude and energy within 2% */
    const char *const extra[] = {"t_end=2", "dt_out=1e-3", NULL};
    run_defaults("oscill", 0, extra, &H0);
    run_defaults("oscill", 1, extra, &H1);
    double f0, a0, f1, a1;
    osc_measure(&H0, 1.5, &f0, &a0);
    osc_measure(&H1, 1.5, &f1, &a1);
    double eE = fabs(H0.E[H0.n - 1] - H1.E[H1.n - 1]) / H1.E[H1.n - 1];
    fprintf(stderr, "oscill defaults vs refined once (2 s): frequency %.3e, amplitude %.3e, energy %.3e\n",
            fabs(f0 - f1) / f1, fabs(a0 - a1) / a1, eE);
    ck_assert_double_lt(fabs(f0 - f1) / f1, 1e-3);
    ck_assert_double_lt(fabs(a0 - a1) / a1, 2e-2);
    ck_assert_double_lt(eE, 2e-2);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("split");
    TCase *tc = tcase_create("scenes");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, photostress_saturates_at_predicted_stress);
    tcase_add_test(tc, bend_thermal_is_negligible_chemical_bends_and_returns);
    tcase_add_test(tc, coupled_scheme_is_second_order_in_time);
    tcase_add_test(tc, coupled_dynamic_is_second_order_in_time);
    tcase_add_test(tc, oscill_grows_with_light_not_without);
    tcase_add_test(tc, failing_split_is_retried_then_reported_with_partial_output);
    tcase_add_test(tc, interrupt_keeps_partial_output);
    tcase_add_test(tc, probe_angle_is_the_elements_own);
    tcase_add_test(tc, time_loop_does_not_allocate);
    tcase_add_test(tc, defaults_are_converged_bend);
    tcase_add_test(tc, defaults_are_converged_photostress);
    tcase_add_test(tc, defaults_are_converged_oscill);
    suite_add_tcase(su, tc);
    return check_run(su);
}
