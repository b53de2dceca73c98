/* test_stability_runs.c -- the stability analysis against time runs of the coupled
 * solver (split.h), seeded at the analysis' steady state (util_stab.h):
 *   - the steady state is the time stepper's fixed point (seeded there, it stays);
 *   - seeded with a small multiple of the leading eigenvector, the run's tip grows or
 *     decays at the eigenvalue's sigma and swings at its frequency (the metrics module's
 *     log-envelope slope and crossing frequency), below and above the threshold;
 *   - the threshold itself, by lce_stab_find, against the sign of those runs on either
 *     side, and on a refined discretization (observed convergence).
 * The full-scene cross-checks (time-run brackets from the scene's own initial state,
 * the bifurcation diagram) are in plots/stability_check.sh and docs/stability.md. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "metrics.h"
#include "util_check.h"
#include "util_scene.h"
#include "util_stab.h"

static void lit_scene(lce_params *p, double J)
{
    char kv[64];
    load(p, "oscill");
    set(p, "decay=on");
    set(p, "tau=1");
    set(p, "damping=0.5");
    set(p, "alpha=1.2");
    snprintf(kv, sizeof kv, "J=%.17g", J);
    set(p, kv);
}

static lce_stab *analysed(const lce_params *p)
{
    char err[1024];
    lce_stab *st = lce_stab_alloc(p, NULL);
    ck_assert_ptr_nonnull(st);
    ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_stab_linearize(st, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(lce_stab_eigen(st, 0, 4), LCE_OK);
    return st;
}

START_TEST(test_steady_is_fixed_point)
{
    /* seeded at the steady state, 0.2 s of time steps (the first a restart) move the tip
     * by round-off only, chemical only and with heat (CN) */
    const char *fx[2] = {"effects=chemical", "effects=both"};
    for (int c = 0; c < 2; c++) {
        lce_params p;
        lit_scene(&p, 1000.0);
        set(&p, fx[c]);
        lce_stab *st = analysed(&p);
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        stab_seed(s, st, NULL, 0.0);
        static double t[1000], y[1000];
        const int n = stab_run(s, 0.2, t, y, 1000);
        double dy = 0.0, dn = 0.0;
        for (int k = 0; k < n; k++) dy = fmax(dy, fabs(y[k] - st->info.tip_y));
        for (int i = 0; i < st->n_cs * st->n_z; i++) dn = fmax(dn, fabs(s->ph->nc0[i] - st->nc[i]));
        fprintf(stderr, "%s: seeded at the steady state, 0.2 s: tip y moved %.2e L, n_c %.2e (tip y = %.6g L)\n",
                fx[c], dy / p.L, dn, st->info.tip_y / p.L);
        ck_assert_double_lt(dy, 1e-10 * p.L);
        ck_assert_double_lt(dn, 1e-12);
        lce_split_free(s);
        lce_stab_free(st);
    }
}
END_TEST

START_TEST(test_steady_fallbacks)
{
    /* the fallbacks of the steady solve (continuation in J; a time march of the split,
     * then Newton) reach the equilibrium Newton finds from the straight beam */
    lce_params p;
    lit_scene(&p, 500.0);
    set(&p, "gravity=9.81");
    char err[1024];
    lce_stab *ref = lce_stab_alloc(&p, NULL);
    ck_assert_msg(lce_stab_steady(ref, NULL, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(ref->info.steady_method, LCE_STEADY_NEWTON);
    for (int m = LCE_STEADY_CONTINUATION; m <= LCE_STEADY_MARCH; m++) {
        lce_stab *st = lce_stab_alloc(&p, NULL);
        st->steady_from = m;
        ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
        ck_assert_int_eq(st->info.steady_method, m);
        double d = 0.0;
        for (int i = 0; i < st->n_cs; i++) d = fmax(d, fabs(st->th[i] - ref->th[i]));
        fprintf(stderr, "steady state by %s (%d steps, %.3g s marched, %d Newton iterations): section "
                "angles within %.2e rad of Newton's from the straight beam\n",
                m == LCE_STEADY_MARCH ? "time march + Newton" : "continuation in J", st->info.steady_substeps,
                st->info.steady_t_march, st->info.steady_iters, d);
        ck_assert_double_lt(d, 1e-12);
        if (m == LCE_STEADY_MARCH) ck_assert_double_gt(st->info.steady_t_march, 1.0);
        lce_stab_free(st);
    }
    lce_stab_free(ref);
}
END_TEST

/* Seed with the leading eigenvector (tip amplitude ~1e-6 L), run t_end, and measure the
 * growth rate and frequency of tip y - its steady value over [t0, t_end]. */
static void run_mode(const lce_params *p, lce_stab *st, double t0, double t_end, double *growth,
                     double *freq, double *amp)
{
    const lce_stab_mode *lead = &st->modes[0];
    double *xr = calloc((size_t)st->nf, sizeof *xr), *xi = calloc((size_t)st->nf, sizeof *xi);
    lce_stab_mode md;
    ck_assert_int_eq(lce_stab_full_vector(st, lead->re + 1e-6, lead->im + 1e-6, xr, xi, &md), LCE_OK);
    double qmax = 0.0;
    for (int a = 0; a < st->nqf; a++) qmax = fmax(qmax, fabs(xr[st->iq + a]));
    lce_split *s = lce_split_alloc(p, NULL);
    ck_assert_ptr_nonnull(s);
    stab_seed(s, st, xr, 1e-6 / qmax);
    const int nmax = (int)(t_end / p->dt) + 10;
    double *t = malloc((size_t)nmax * sizeof *t), *y = malloc((size_t)nmax * sizeof *y);
    const int n = stab_run(s, t_end, t, y, nmax);
    int k0 = 0;
    while (k0 < n && t[k0] < t0) k0++;
    for (int k = 0; k < n; k++) y[k] -= st->info.tip_y;
    lce_osc_opts o;
    lce_osc_defaults(&o, p->L);
    o.static_tol = 1e-12;
    lce_osc r;
    ck_assert_int_eq(lce_osc_analyze(&o, n - k0, t + k0, y + k0, NULL, NULL, NULL, &r), LCE_OK);
    *growth = r.growth_per_s;
    *freq = r.freq_Hz;
    *amp = r.amp_m;
    free(t); free(y); free(xr); free(xi);
    lce_split_free(s);
}

START_TEST(test_growth_matches_sigma)
{
    /* below (J = 600) and above (J = 1000) the threshold: the seeded run's growth rate and
     * frequency against the leading eigenvalue; at J = 1000 again with dt/2: the
     * differences are the time step's, second order; and with Kelvin-Voigt, gravity, a
     * tip mass and load (internal forces at the equilibrium: every damping term acts) */
    const double Js[4] = {600.0, 1000.0, 1000.0, 1500.0};
    double dg[4], df[4];
    for (int c = 0; c < 4; c++) {
        lce_params p;
        lit_scene(&p, Js[c]);
        if (c == 2) set(&p, "dt=2.5e-4");
        if (c == 3) {
            set(&p, "eta=300");
            set(&p, "gravity=9.81");
            set(&p, "tip_mass=3e-7");
            set(&p, "tip_force_x=-2e-7");
        }
        lce_stab *st = analysed(&p);
        const lce_stab_mode *md = &st->modes[0];
        const double f = md->im / (2.0 * 3.14159265358979323846);
        double g, fr, amp;
        run_mode(&p, st, 0.5, 4.0, &g, &fr, &amp);
        dg[c] = g - md->re;
        df[c] = fr / f - 1.0;
        fprintf(stderr, "J = %g, dt = %g, eta = %g: sigma %.6f 1/s, run %.6f (diff %.2e); freq %.6f Hz, run %.6f "
                "(rel. %.2e); amplitude %.2e L\n", Js[c], p.dt, p.eta, md->re, g, dg[c], f, fr, df[c], amp / p.L);
        ck_assert_double_lt(fabs(dg[c]), 1e-3);
        ck_assert_double_lt(fabs(df[c]), 5e-4);
        ck_assert_double_lt(amp, 1e-5 * p.L);   /* linear regime */
        lce_stab_free(st);
    }
    const double og = log(dg[1] / dg[2]) / log(2.0), of = log(df[1] / df[2]) / log(2.0);
    fprintf(stderr, "run - analysis, observed order in dt: growth %.2f, frequency %.2f\n", og, of);
    ck_assert_double_gt(og, 1.7);
    ck_assert_double_gt(of, 1.8);
    ck_assert_double_lt(og, 2.3);
    ck_assert_double_lt(of, 2.2);
}
END_TEST

START_TEST(test_grazing_one_sided)
{
    /* the limit-cycle scene: light along the straight beam (alpha = pi/2), every section at
     * grazing incidence and dark, linearized by the odd part of its column (stability.h);
     * seeded runs (the rod part of the leading eigenvector: an odd n_c perturbation would
     * be negative in half the layers; its own part builds up in the first second) grow
     * or decay at sigma below and above the threshold, at its frequency */
    const double Js[2] = {2300.0, 3500.0};
    for (int c = 0; c < 2; c++) {
        lce_params p;
        char kv[64];
        load(&p, "oscill_sustained");
        snprintf(kv, sizeof kv, "J=%g", Js[c]);
        set(&p, kv);
        lce_stab *st = analysed(&p);
        ck_assert_int_eq(st->info.n_graze_odd, st->n_cs);
        const lce_stab_mode *md = &st->modes[0];
        double *xr = calloc((size_t)st->nf, sizeof *xr), *xi = calloc((size_t)st->nf, sizeof *xi);
        lce_stab_mode vm;
        ck_assert_int_eq(lce_stab_full_vector(st, md->re + 1e-6, md->im + 1e-6, xr, xi, &vm), LCE_OK);
        double qmax = 0.0;
        for (int a = 0; a < st->nqf; a++) qmax = fmax(qmax, fabs(xr[st->iq + a]));
        for (int k = st->in; k < st->nf; k++) xr[k] = 0.0;
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        stab_seed(s, st, xr, 1e-6 / qmax);
        const double t_end = 6.0;
        const int nmax = (int)(t_end / p.dt) + 10;
        double *t = malloc((size_t)nmax * sizeof *t), *y = malloc((size_t)nmax * sizeof *y);
        const int n = stab_run(s, t_end, t, y, nmax);
        int k0 = 0;
        while (k0 < n && t[k0] < 2.0) k0++;
        lce_osc_opts o;
        lce_osc_defaults(&o, p.L);
        o.static_tol = 1e-12;
        lce_osc r;
        ck_assert_int_eq(lce_osc_analyze(&o, n - k0, t + k0, y + k0, NULL, NULL, NULL, &r), LCE_OK);
        const double f = md->im / (2.0 * 3.14159265358979323846);
        fprintf(stderr, "oscill_sustained (alpha = pi/2, one-sided at %d sections), J = %g: sigma %+.5f, run "
                "%+.5f 1/s (diff %.2e); freq %.5f Hz, run %.5f (rel. %.2e); amplitude %.2e L\n",
                st->info.n_graze_odd, Js[c], md->re, r.growth_per_s, r.growth_per_s - md->re, f, r.freq_Hz,
                r.freq_Hz / f - 1.0, r.amp_m / p.L);
        ck_assert_double_lt(fabs(r.growth_per_s - md->re), 5e-3);
        ck_assert_double_lt(fabs(r.freq_Hz / f - 1.0), 1e-3);
        ck_assert_double_lt(r.amp_m, 1e-4 * p.L);
        free(t); free(y); free(xr); free(xi);
        lce_split_free(s);
        lce_stab_free(st);
    }
}
END_TEST

static double threshold(const lce_params *p, double lo, double hi, int points, double *freq)
{
    char err[1024];
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = lo;
    o.hi = hi;
    o.points = points;
    static lce_stab_find_result r;
    ck_assert_msg(lce_stab_find(p, &o, &r, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(r.n_cross, 1);
    ck_assert_int_eq(r.crit_dir[0], 1);
    ck_assert_double_lt(r.crit_width[0], 1e-5 * r.crit[0]);
    if (freq) *freq = r.crit_freq[0];
    return r.crit[0];
}

START_TEST(test_crossing_across_grazing)
{
    /* oscill_sustained at alpha = 1.26: between J = 9800 (unstable) and 10600 (stable) the
     * equilibrium passes a section through grazing incidence, where no linearization
     * applies (sigma jumps there): the crossing is reported as its bracket, not refined,
     * with the reason, and --find goes on (it was an exit-3 failure) */
    lce_params p;
    load(&p, "oscill_sustained");
    set(&p, "alpha=1.2617993877991494");
    char err[1024];
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = 9000.0;   /* grazing: skipped */
    o.hi = 10600.0;
    o.points = 3;
    o.all = 1;
    static lce_stab_find_result r;
    ck_assert_msg(lce_stab_find(&p, &o, &r, err, sizeof err) == LCE_OK, "%s", err);
    fprintf(stderr, "alpha = 1.26, J in [9000, 10600]: %d crossing(s), refined %d, J %.6g, width %.4g (%s)\n",
            r.n_cross, r.n_cross ? r.crit_refined[0] : -1, r.crit[0], r.crit_width[0], r.cross_note);
    ck_assert_int_eq(r.n_cross, 1);
    ck_assert_int_eq(r.crit_refined[0], 0);
    ck_assert_int_eq(r.crit_dir[0], -1);
    ck_assert_double_le(r.crit_width[0], 800.0 + 1e-9);
    ck_assert_double_ge(r.crit[0], 9800.0 - 1e-9);
    ck_assert_double_le(r.crit[0], 10600.0 + 1e-9);
    ck_assert_msg(strstr(r.cross_note, "grazes") != NULL, "%s", r.cross_note);
    ck_assert_int_ge(r.n_skipped, 2);
}
END_TEST

START_TEST(test_threshold_vs_runs)
{
    /* the critical J (first crossing from 300) against seeded runs 1 % either side: the
     * one below decays, the one above grows, and swings at the onset frequency */
    lce_params p;
    lit_scene(&p, 1000.0);
    double fc;
    const double Jc = threshold(&p, 300.0, 3000.0, 6, &fc);
    double g[2], fr[2];
    for (int s = 0; s < 2; s++) {
        lit_scene(&p, Jc * (s ? 1.01 : 0.99));
        lce_stab *st = analysed(&p);
        double amp;
        run_mode(&p, st, 0.5, 4.0, &g[s], &fr[s], &amp);
        fprintf(stderr, "J_c = %.6f W/m^2 (onset %.6f Hz); seeded run at J_c %s 1 %%: growth %+.6f 1/s "
                "(sigma %+.6f), frequency %.6f Hz (%.2e of the onset)\n", Jc, fc, s ? "+" : "-", g[s],
                st->modes[0].re, fr[s], fr[s] / fc - 1.0);
        lce_stab_free(st);
    }
    ck_assert_double_lt(g[0], 0.0);
    ck_assert_double_gt(g[1], 0.0);
    ck_assert_double_lt(fabs(fr[1] / fc - 1.0), 5e-3);
}
END_TEST

START_TEST(test_threshold_converges)
{
    /* the threshold on refined discretizations: n_s = 16, 24, 32 (uniform mesh; the
     * observed order) and n_z = 8, 16 */
    lce_params p;
    double Jc[4];
    const char *ns[4] = {"n_s=16", "n_s=24", "n_s=32", "n_s=16"};
    for (int k = 0; k < 4; k++) {
        lit_scene(&p, 1000.0);
        set(&p, "mesh_grade=1");
        set(&p, ns[k]);
        if (k == 3) set(&p, "n_z=16");
        Jc[k] = threshold(&p, 700.0, 800.0, 3, NULL);
        fprintf(stderr, "uniform mesh, %s n_z = %d: J_c = %.6f W/m^2\n", ns[k], p.n_z, Jc[k]);
    }
    const double r = (Jc[1] - Jc[0]) / (Jc[2] - Jc[1]);
    /* for error C h^p: r = (16^-p - 24^-p)/(24^-p - 32^-p); solve for p by bisection */
    double lo = 0.5, hi = 6.0;
    for (int it = 0; it < 60; it++) {
        const double q = 0.5 * (lo + hi);
        const double rq = (pow(16, -q) - pow(24, -q)) / (pow(24, -q) - pow(32, -q));
        if (rq < r) lo = q;
        else hi = q;
    }
    const double order = 0.5 * (lo + hi);
    const double ext = Jc[2] + (Jc[2] - Jc[1]) * pow(32, -order) / (pow(24, -order) - pow(32, -order));
    fprintf(stderr, "threshold: n_s 16 -> 32 changes it by %.3f %%, n_z 8 -> 16 by %.2e %%; observed order "
            "in n_s %.2f, extrapolated J_c = %.4f (n_s = 16 off by %.3f %%)\n",
            100.0 * (Jc[2] / Jc[0] - 1.0), 100.0 * (Jc[3] / Jc[0] - 1.0), order, ext, 100.0 * (Jc[0] / ext - 1.0));
    ck_assert_double_lt(fabs(Jc[2] / Jc[0] - 1.0), 0.01);
    ck_assert_double_lt(fabs(Jc[3] / Jc[0] - 1.0), 1e-5);
    ck_assert_double_gt(order, 1.7);
    ck_assert_double_lt(order, 2.3);
}
END_TEST

Suite *stability_runs_suite(void);
Suite *stability_runs_suite(void)
{
    Suite *s = suite_create("stability_runs");
    TCase *tc = tcase_create("runs");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_steady_is_fixed_point);
    tcase_add_test(tc, test_steady_fallbacks);
    tcase_add_test(tc, test_growth_matches_sigma);
    tcase_add_test(tc, test_threshold_vs_runs);
    tcase_add_test(tc, test_crossing_across_grazing);
    tcase_add_test(tc, test_grazing_one_sided);
    tcase_add_test(tc, test_threshold_converges);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(stability_runs_suite());
}
