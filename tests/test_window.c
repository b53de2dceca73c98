/* test_window.c -- the oscillation metrics of a run (split_window.c): the recorder's
 * ring against the direct analysis of the same rows; the oscill scene against the
 * definitions of plots/bench.sh over the same window; the decay rate of a viscously
 * damped free vibration against its exact value c/2; free vibration told from decay;
 * quasi-static runs without metrics; every history row of the window kept (light
 * switches too); and the hook of a continued run: history.tsv read back into a fresh
 * window gives the same metrics bit for bit. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "output.h"
#include "util_check.h"
#include "util_scene.h"

#define M_PI 3.14159265358979323846

static void setup(void) { mk_tmp(); }
static void teardown(void) { rm_tmp(); }

/* ---- the recorder ------------------------------------------------------------------- */

static double sig(double t) { return 1e-3 * sin(2 * M_PI * 30.0 * t) + 1e-4 * t; }

static void same_result(const lce_osc *a, const lce_osc *b)
{
    ck_assert_int_eq(a->state, b->state);
    ck_assert_int_eq(a->cycles, b->cycles);
    ck_assert(memcmp(&a->freq_Hz, &b->freq_Hz, sizeof(double)) == 0);
    ck_assert(memcmp(&a->amp_m, &b->amp_m, sizeof(double)) == 0);
    ck_assert(memcmp(&a->mean_m, &b->mean_m, sizeof(double)) == 0);
    ck_assert(memcmp(&a->growth_per_s, &b->growth_per_s, sizeof(double)) == 0 ||
              (isnan(a->growth_per_s) && isnan(b->growth_per_s)));
    ck_assert(memcmp(&a->t_first, &b->t_first, sizeof(double)) == 0);
    ck_assert(memcmp(&a->t_last, &b->t_last, sizeof(double)) == 0);
}

START_TEST(ring_keeps_the_last_rows_in_order)
{
    enum { CAP = 200, N = 1000 };
    static double t[N], y[N], ek[N];
    int rc;
    lce_osc_rec *r = lce_osc_rec_alloc(CAP, 0.25, 0, &rc);
    ck_assert_ptr_nonnull(r);
    lce_osc_opts o;
    lce_osc_defaults(&o, 5e-3);
    for (int round = 0; round < 2; round++) {
        int lo = round ? 500 : 0, hi = round ? N : 500;
        for (int i = lo; i < hi; i++) {
            t[i] = 1e-3 * i;
            y[i] = sig(t[i]);
            ek[i] = y[i] * y[i];
            lce_osc_rec_push(r, t[i], y[i], ek[i], NAN, NAN, NAN);
            if (i % 7 == 0) lce_osc_rec_push(r, t[i], 1.0, 1.0, NAN, NAN, NAN);   /* not after the last: ignored */
        }
        /* rows from t = 0.25 (index 250) on, the last CAP of them */
        ck_assert_int_eq(r->n, CAP);
        ck_assert_int_eq(r->dropped, hi - 250 - CAP);
        lce_osc a, b;
        ck_assert_int_eq(lce_osc_rec_analyze(r, &o, &a), LCE_OK);
        for (int k = 0; k < CAP; k++) ck_assert(r->t[k] == t[hi - CAP + k] && r->y[k] == y[hi - CAP + k]);
        ck_assert_int_eq(lce_osc_analyze(&o, CAP, t + hi - CAP, y + hi - CAP, NULL, NULL, ek + hi - CAP, &b), LCE_OK);
        same_result(&a, &b);
        fprintf(stderr, "ring, round %d: %ld rows kept, %ld dropped, f = %.9g Hz\n", round, r->n, r->dropped, a.freq_Hz);
    }
    lce_osc_rec_free(r);
    ck_assert_ptr_null(lce_osc_rec_alloc(0, 0.0, 0, &rc));
    ck_assert_int_eq(rc, LCE_EARG);
    /* one row: too few to say anything */
    r = lce_osc_rec_alloc(4, 0.0, 1, &rc);
    lce_osc_rec_push(r, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    lce_osc m;
    ck_assert_int_eq(lce_osc_rec_analyze(r, &o, &m), LCE_EARG);
    ck_assert_int_eq(m.state, LCE_OSC_TOO_FEW_CYCLES);
    lce_osc_rec_free(r);
}
END_TEST

/* ---- runs ------------------------------------------------------------------------------ */

static lce_split *run_scene(lce_params *p, const char *scene, const char *const *sets, const char *tag)
{
    load(p, scene);
    set(p, "dt_shape=0");
    for (int k = 0; sets[k]; k++) set(p, sets[k]);
    lce_split *s = lce_split_alloc(p, NULL);
    ck_assert_ptr_nonnull(s);
    char dir[512];
    snprintf(dir, sizeof dir, "%s/%s", tmpdir, tag);
    ck_assert_int_eq(run_into(s, dir, NULL), LCE_OK);
    return s;
}

static char *summary_of(const char *tag)
{
    char path[512];
    size_t n;
    snprintf(path, sizeof path, "%s/%s/summary.tsv", tmpdir, tag);
    char *t = read_all(path, &n);
    ck_assert_ptr_nonnull(t);
    return t;
}

START_TEST(oscill_against_the_bench_definitions)
{
    /* plots/bench.sh: frequency from the upward crossings of y = 0 in the second half of
     * the run, located by the chord; amplitude (max - min)/2 of the samples (over its
     * last second).  Here over the same window, the second half: the metrics locate
     * the crossings of the mean on a cubic and refine the extremes by a parabola. */
    lce_params p;
    const char *sets[] = {"t_end=4", "metrics_window=0.5", NULL};
    lce_split *s = run_scene(&p, "oscill", sets, "osc");
    lce_osc m;
    ck_assert_int_eq(lce_split_metrics(s, &m), LCE_OK);
    const lce_osc_rec *w = s->win;
    int c = 0;
    double t0 = 0, t1 = 0, mx = -INFINITY, mn = INFINITY;
    for (long i = 1; i < w->n; i++)
        if (w->y[i - 1] < 0 && w->y[i] >= 0) {
            double tc = w->t[i - 1] - w->y[i - 1] * (w->t[i] - w->t[i - 1]) / (w->y[i] - w->y[i - 1]);
            if (!c) t0 = tc;
            t1 = tc;
            c++;
        }
    for (long i = 0; i < w->n; i++) { mx = fmax(mx, w->y[i]); mn = fmin(mn, w->y[i]); }
    double fb = (c - 1) / (t1 - t0), Rb = 0.5 * (mx - mn);
    fprintf(stderr, "oscill 4 s, window [%g, %g] s (%ld rows): metrics f = %.9g Hz, K = %d, half range %.9g m, "
            "last cycle %.9g m, %s; bench f = %.9g Hz (%d cycles), half range %.9g m: rel. diff f %.2e, range %.2e\n",
            m.t_first, m.t_last, w->n, m.freq_Hz, m.cycles, m.half_range_m, m.amp_m, lce_osc_state_name(m.state), fb,
            c - 1, Rb, m.freq_Hz / fb - 1, m.half_range_m / Rb - 1);
    ck_assert_int_eq(m.cycles, c - 1);
    ck_assert_double_eq_tol(m.t_first, 2.0, 1e-9);
    ck_assert_double_lt(fabs(m.freq_Hz / fb - 1), 5e-6);         /* measured 2.8e-6 */
    /* the refined extremes lie beyond the samples, by at most what a sample can miss a
     * sine's peak by: A (1 - cos(w dt_out / 2)) ~ A (w dt_out)^2 / 8 */
    double miss = 1.0 - cos(M_PI * m.freq_Hz * p.dt_out);
    fprintf(stderr, "half range: refined minus sampled %.2e of it, at most %.2e for a sine\n", m.half_range_m / Rb - 1, miss);
    ck_assert_double_ge(m.half_range_m, Rb);
    ck_assert_double_le(m.half_range_m / Rb - 1, miss);
    /* at 4 s the envelope is nearly constant (growth 4.7e-4 a cycle, inside the 5e-3 of
     * "constant"), but the ledger sees the light still adding 3e-3 of the energy every
     * cycle and nothing dissipating it but the time integrator (the scene's
     * generalized-alpha, rho_inf = 0.75: W_num 8.3e-6 of the energy a cycle): growing, not
     * a limit cycle, not free */
    fprintf(stderr, "ledger over the window: W_light %.4g J, W_diss %.4g J, W_num %.4g J a cycle, E_cycle %.4g J\n",
            m.W_light_cycle, m.W_diss_cycle, m.W_num_cycle, m.E_cycle);
    ck_assert_double_gt(m.W_light_cycle, 1e-3 * m.E_cycle);
    ck_assert_double_eq(m.W_diss_cycle, 0.0);
    ck_assert_double_gt(m.W_num_cycle, 0.0);
    ck_assert_double_lt(m.W_num_cycle, 3e-5 * m.E_cycle);
    ck_assert_str_eq(lce_osc_state_name(m.state), "growing");
    char *sum = summary_of("osc");
    ck_assert(strstr(sum, "\nosc_state\tgrowing\n") && strstr(sum, "\nosc_cycles\t37\n") &&
              strstr(sum, "\nosc_W_diss_cycle_J\t0\n") && strstr(sum, "\nosc_ledger\ton"));
    free(sum);
    lce_split_free(s);
}
END_TEST

START_TEST(frequency_error_bounds_a_refined_run)
{
    /* oscill to 4 s (still growing, 0.1 %/s) and the same with half the step and twice
     * the elements: the frequency of the last 0.8 s within osc_freq_err_Hz, which holds
     * the steps' period error (w1 dt)^2/12 = 2.9e-4 (split_tol.c) besides the window's
     * scatter and drift; the stated error is also not above 1e-3 of the frequency */
    lce_params p;
    const char *base[] = {"t_end=4", NULL};
    const char *fine[] = {"t_end=4", "dt=2.5e-4", "n_s=40", NULL};
    lce_split *a = run_scene(&p, "oscill", base, "base");
    lce_split *b = run_scene(&p, "oscill", fine, "fine");
    lce_osc ma, mb;
    ck_assert_int_eq(lce_split_metrics(a, &ma), LCE_OK);
    ck_assert_int_eq(lce_split_metrics(b, &mb), LCE_OK);
    fprintf(stderr, "oscill 4 s: %.6f +- %.2e Hz, refined %.6f +- %.2e Hz: off by %.2e Hz (%.2f of the stated); "
            "amplitude %.6e +- %.1e m, refined %.6e m: off by %.1e m (the amplitude's discretization error, "
            "not in osc_amp_err_m where tol does not judge the run)\n", ma.freq_Hz, ma.freq_err_Hz, mb.freq_Hz,
            mb.freq_err_Hz, ma.freq_Hz - mb.freq_Hz, fabs(ma.freq_Hz - mb.freq_Hz) / ma.freq_err_Hz, ma.amp_m,
            ma.amp_err_m, mb.amp_m, ma.amp_m - mb.amp_m);
    ck_assert_double_le(fabs(ma.freq_Hz - mb.freq_Hz), ma.freq_err_Hz);
    ck_assert_double_lt(ma.freq_err_Hz, 1e-3 * ma.freq_Hz);
    /* the steps' period error is in it: the window's own error (the same rows analyzed
     * without it) plus f (w1 dt)^2/12 at the fixed dt = 5e-4 s (graded mesh: no
     * elements' part) */
    lce_osc_opts o0;
    lce_osc_defaults(&o0, p.L);
    lce_osc m0;
    ck_assert_int_eq(lce_osc_analyze(&o0, (int)a->win->n, a->win->t, a->win->y, NULL, NULL, NULL, &m0), LCE_OK);
    fprintf(stderr, "  of which the window's %.3e Hz, the steps' %.3e Hz\n", m0.freq_err_Hz, ma.freq_err_Hz - m0.freq_err_Hz);
    ck_assert_double_eq_tol(ma.freq_err_Hz - m0.freq_err_Hz, ma.freq_Hz * lce_split_period_steps(&p, 5e-4),
                            1e-3 * ma.freq_Hz * lce_split_period_steps(&p, 5e-4));
    ck_assert_double_lt(mb.freq_err_Hz, ma.freq_err_Hz);   /* the finer run claims less */
    char *sum = summary_of("base");
    ck_assert(strstr(sum, "\nosc_freq_err_Hz\t") && strstr(sum, "\nosc_amp_err_m\t") &&
              strstr(sum, "\nosc_amp_limit_m\t") && strstr(sum, "\nosc_settle_s\t"));
    free(sum);
    lce_split_free(a);
    lce_split_free(b);
}
END_TEST

START_TEST(damped_free_vibration_decays_at_half_the_damping_rate)
{
    /* Light off: the released arc swings freely.  The viscous force -c rho A v is
     * proportional to the mass, so every mode decays as e^{-c t / 2} (rotary inertia,
     * undamped, is (h/L)^2 ~ 4e-6 of the mass here).  Undamped, the envelope stays
     * (free_vibration); damped, the measured rate minus the undamped one is -c/2. */
    lce_params p;
    const char *free_sets[] = {"t_end=1.5", "J=0", "metrics_window=0.5", NULL};
    const char *damp_sets[] = {"t_end=1.5", "J=0", "metrics_window=0.5", "damping=0.5", NULL};
    lce_split *a = run_scene(&p, "oscill", free_sets, "free");
    lce_split *b = run_scene(&p, "oscill", damp_sets, "damped");
    lce_osc ma, mb;
    ck_assert_int_eq(lce_split_metrics(a, &ma), LCE_OK);
    ck_assert_int_eq(lce_split_metrics(b, &mb), LCE_OK);
    double rate = mb.growth_per_s - ma.growth_per_s;
    fprintf(stderr, "free vibration: %s, growth %.4g/s, f %.6g Hz; damped c = 0.5/s: %s, growth %.4g/s, "
            "difference %.5g/s against -c/2 = -0.25 (error %.2e)\n", lce_osc_state_name(ma.state), ma.growth_per_s,
            ma.freq_Hz, lce_osc_state_name(mb.state), mb.growth_per_s, rate, rate + 0.25);
    ck_assert_str_eq(lce_osc_state_name(ma.state), "free_vibration");
    ck_assert_str_eq(lce_osc_state_name(mb.state), "decaying");
    ck_assert_double_lt(fabs(rate + 0.25), 3e-3);   /* measured 7e-4 */
    lce_split_free(a);
    lce_split_free(b);
}
END_TEST

START_TEST(quasi_static_runs_have_no_metrics)
{
    lce_params p;
    const char *sets[] = {"t_end=0.5", NULL};
    lce_split *s = run_scene(&p, "bend", sets, "bend");
    lce_osc m;
    ck_assert_int_eq(lce_split_metrics(s, &m), LCE_EARG);
    ck_assert(isinf(lce_split_window_from(s)));
    char *sum = summary_of("bend");
    ck_assert(!strstr(sum, "osc_"));
    free(sum);
    lce_split_free(s);
}
END_TEST

typedef struct { lce_split *s; long rows, in_window; } feed_t;

static void feed_row(void *ctx, const double *v)
{
    feed_t *f = ctx;
    f->rows++;
    if (v[0] >= lce_split_window_from(f->s)) f->in_window++;
    lce_split_window_row(f->s, v[0], v[1], v[2], v[3], v[4], v[5]);
}

START_TEST(history_read_back_gives_the_same_metrics)
{
    /* Pulsed light with switches off the output grid: the window holds every history
     * row from t_from on (output rows, switch rows, the end), none dropped; the rows
     * read back from history.tsv into a fresh solver's window (what a continued run
     * does with the rows before its restart point) give the same metrics bit for bit. */
    lce_params p;
    const char *sets[] = {"t_end=3", "dt_out=0.01", "pulse_on=0.0123", "pulse_off=0.0371", NULL};
    lce_split *s = run_scene(&p, "oscill", sets, "pulsed");
    lce_osc m1, m2;
    ck_assert_int_eq(lce_split_metrics(s, &m1), LCE_OK);
    lce_split *s2 = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s2);
    char path[512];
    snprintf(path, sizeof path, "%s/pulsed/history.tsv", tmpdir);
    static const char *const COLS[] = {"t", "tip_y", "E_kin", "W_light", "W_diss", "W_num"};
    feed_t f = {s2, 0, 0};
    ck_assert_int_eq(lce_table_read(path, 6, COLS, feed_row, &f), LCE_OK);
    fprintf(stderr, "pulsed oscill: %ld history rows, %ld in the window from %.9g s; kept %ld (cap %ld), "
            "dropped %ld; %s, f %.6g Hz, amp %.6g m\n", f.rows, f.in_window, lce_split_window_from(s), s->win->n,
            s->win->cap, s->win->dropped, lce_osc_state_name(m1.state), m1.freq_Hz, m1.amp_m);
    ck_assert_int_eq(s->win->n, f.in_window);
    ck_assert_int_eq(s->win->dropped, 0);
    ck_assert_int_gt(f.in_window, 60 + 20);   /* output rows and switch rows */
    ck_assert_int_eq(s2->win->n, f.in_window);
    lce_osc_opts o;
    lce_osc_defaults(&o, p.L);
    ck_assert_int_eq(lce_osc_rec_analyze(s2->win, &o, &m2), LCE_OK);
    same_result(&m1, &m2);
    /* a bad table is refused, not misread */
    FILE *bad = fopen(path, "a");
    ck_assert_ptr_nonnull(bad);
    fputs("1\t2\n", bad);
    fclose(bad);
    f.rows = 0;
    ck_assert_int_eq(lce_table_read(path, 6, COLS, feed_row, &f), LCE_EPARSE);
    lce_split_free(s2);
    lce_split_free(s);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("window");
    TCase *tc = tcase_create("window");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 240);
    tcase_add_test(tc, ring_keeps_the_last_rows_in_order);
    tcase_add_test(tc, oscill_against_the_bench_definitions);
    tcase_add_test(tc, damped_free_vibration_decays_at_half_the_damping_rate);
    tcase_add_test(tc, frequency_error_bounds_a_refined_run);
    tcase_add_test(tc, quasi_static_runs_have_no_metrics);
    tcase_add_test(tc, history_read_back_gives_the_same_metrics);
    suite_add_tcase(su, tc);
    return check_run(su);
}
