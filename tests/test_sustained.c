/* test_sustained.c -- the limit-cycle scene (data/oscill_sustained.scene) reaches a true
 * limit cycle: started from tip_angle0 = -0.05 and -0.3 the runs end on the same
 * amplitude and frequency (within 1%), and over the last cycles the light's work per
 * cycle equals the dissipation per cycle (the energy ledger, within 1e-3).  The scene as
 * shipped, shortened to T_RUN; the oscillation metrics are metrics.h's on the last WINDOW
 * seconds, sampled every step.  Also: history.tsv's tip_vy is the tip's velocity (the
 * Newmark trapezoid (y_k+1 - y_k)/dt = (v_k + v_k+1)/2 of the rows, and the central
 * difference of tip_y to its O(dt^2)).  Measured numbers on stderr. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "metrics.h"
#include "output.h"
#include "util_check.h"
#include "util_scene.h"

#define T_RUN 12.0      /* [s]: the cycle is reached by ~8 s (docs/sustained.md) */
#define WINDOW 2.0      /* [s]: the last ~37 cycles */
#define NMAX 8192

typedef struct {
    int n;
    double t0;          /* record from here */
    double t[NMAX], y[NMAX], wl[NMAX], wd[NMAX], wn[NMAX], ek[NMAX];
} rec_t;

static void record(const lce_split *s, void *vctx)
{
    rec_t *r = vctx;
    if (s->t < r->t0 - 1e-12 || r->n >= NMAX) return;
    const lce_rod *rod = s->rod;
    r->t[r->n] = s->t;
    r->y[r->n] = rod->y[s->n_s];
    r->wl[r->n] = rod->W_light;
    r->wd[r->n] = rod->W_diss;
    r->wn[r->n] = rod->W_num;
    r->ek[r->n] = rod->E_kin;
    r->n++;
}

static void run_scene(double tip_angle0, rec_t *r, lce_osc *o)
{
    lce_params p;
    load(&p, "oscill_sustained");
    char kv[64];
    snprintf(kv, sizeof kv, "tip_angle0=%.17g", tip_angle0);
    set(&p, kv);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    memset(r, 0, sizeof *r);
    r->t0 = T_RUN - WINDOW;
    ck_assert_int_eq(run_to(s, T_RUN, record, r), LCE_OK);
    ck_assert_int_lt(r->n, NMAX);
    lce_osc_opts oo;
    lce_osc_defaults(&oo, p.L);
    oo.dissipative = 1;
    ck_assert_int_eq(lce_osc_analyze(&oo, r->n, r->t, r->y, r->wl, r->wd, r->ek, o), LCE_OK);
    lce_split_free(s);
}

START_TEST(two_starts_one_limit_cycle_light_work_equals_dissipation)
{
    static rec_t ra, rb;
    lce_osc a, b;
    run_scene(-0.05, &ra, &a);
    run_scene(-0.3, &rb, &b);
    double dA = fabs(a.amp_m - b.amp_m) / a.amp_m, dF = fabs(a.freq_Hz - b.freq_Hz) / a.freq_Hz;
    double ba = (a.W_light_cycle - a.W_diss_cycle) / a.W_diss_cycle;
    double bb = (b.W_light_cycle - b.W_diss_cycle) / b.W_diss_cycle;
    double wn = fabs(ra.wn[ra.n - 1] - ra.wn[0]) / a.cycles / a.W_diss_cycle;
    fprintf(stderr, "oscill_sustained to %g s, last %g s (%d cycles): from -0.05: %s, %.7f Hz, amplitude "
            "%.7e m, growth %.1e per cycle, W_light %.6e J, W_diss %.6e J per cycle (%+.1e); from -0.3: %s, "
            "%.7f Hz, %.7e m, growth %.1e, W_light %.6e, W_diss %.6e (%+.1e); starts differ by: "
            "amplitude %.1e, frequency %.1e; |W_num| per cycle %.1e of W_diss\n",
            T_RUN, WINDOW, a.cycles, lce_osc_state_name(a.state), a.freq_Hz, a.amp_m, a.growth_per_cycle,
            a.W_light_cycle, a.W_diss_cycle, ba, lce_osc_state_name(b.state), b.freq_Hz, b.amp_m,
            b.growth_per_cycle, b.W_light_cycle, b.W_diss_cycle, bb, dA, dF, wn);
    ck_assert_int_ge(a.cycles, 30);
    ck_assert_int_ge(b.cycles, 30);
    /* metrics.h: a constant envelope fed by the light (W_light > 0 per cycle) */
    ck_assert_int_eq(a.state, LCE_OSC_LIMIT_CYCLE);
    ck_assert_int_eq(b.state, LCE_OSC_LIMIT_CYCLE);
    ck_assert_double_gt(a.W_light_cycle, 0.0);
    ck_assert_double_lt(dA, 1e-2);
    ck_assert_double_lt(dF, 1e-2);
    ck_assert_double_lt(fabs(ba), 1e-3);
    ck_assert_double_lt(fabs(bb), 1e-3);
}
END_TEST

/* ---- tip_vy ------------------------------------------------------------------------- */

/* Column `name` of the header line h ("# t\ttip_x..."): its index, or -1. */
static int column(const char *h, const char *name)
{
    const char *q = h + 2;
    size_t len = strlen(name);
    for (int c = 0; *q && *q != '\n'; c++) {
        size_t w = strcspn(q, "\t\n");
        if (w == len && strncmp(q, name, len) == 0) return c;
        q += w;
        if (*q == '\t') q++;
    }
    return -1;
}

START_TEST(tip_vy_is_the_tip_velocity)
{
    lce_params p;
    load(&p, "oscill_sustained");
    set(&p, "t_end=0.5");
    set(&p, "dt_out=5e-4");   /* every step a row */
    set(&p, "dt_shape=0");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    char err[512], path[512];
    static char summary[65536];
    lce_out *o = NULL;
    lce_out_opts oo = {1, NULL, NULL};
    ck_assert_int_eq(lce_out_open(&o, tmpdir, &oo, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_split_run(s, o, NULL, NULL, NULL), LCE_OK);
    ck_assert_int_ge(lce_split_summary(s, LCE_OK, summary, sizeof summary), 0);
    ck_assert_int_eq(lce_out_finish(o, summary, 1, err, sizeof err), LCE_OK);
    lce_out_close(o);
    lce_split_free(s);
    snprintf(path, sizeof path, "%s/history.tsv", tmpdir);
    size_t n;
    char *h = read_all(path, &n);
    ck_assert_ptr_nonnull(h);
    int ct = column(h, "t"), cy = column(h, "tip_y"), cv = column(h, "tip_vy");
    ck_assert(ct == 0 && cy == 2 && cv == HIST_NCOL - 1);
    static double t[2048], y[2048], v[2048];
    int m = 0;
    for (char *line = h; *line && m < 2048; line = strchr(line, '\n') + 1) {
        if (line[0] != '#') {
            char *q = line;
            for (int c = 0; c < HIST_NCOL; c++) {
                double x = strtod(q, &q);
                if (c == ct) t[m] = x;
                if (c == cy) y[m] = x;
                if (c == cv) v[m] = x;
            }
            m++;
        }
        if (!strchr(line, '\n')) break;
    }
    free(h);
    rm_tmp();
    double vmax = 0.0, trap = 0.0, cen = 0.0;
    for (int k = 0; k < m; k++) vmax = fmax(vmax, fabs(v[k]));
    for (int k = 1; k < m; k++) {
        double dt = t[k] - t[k - 1];
        trap = fmax(trap, fabs((y[k] - y[k - 1]) / dt - 0.5 * (v[k] + v[k - 1])));
        /* after the release's high modes have died out (Kelvin-Voigt: mode 2 at 46/s) */
        if (k + 1 < m && t[k] > 0.2)
            cen = fmax(cen, fabs((y[k + 1] - y[k - 1]) / (t[k + 1] - t[k - 1]) - v[k]));
    }
    /* (omega dt)^2 / 4 with omega = 2 pi 18.8 Hz, dt = 5e-4: 8.7e-4 of the speed */
    fprintf(stderr, "tip_vy over %d rows (0.5 s, every step): max |v| %.4e m/s; trapezoid (y_k+1 - y_k)/dt - "
            "(v_k + v_k+1)/2: %.2e of max |v|; central difference - v after 0.2 s: %.2e of max |v|\n",
            m, vmax, trap / vmax, cen / vmax);
    ck_assert_int_ge(m, 1000);
    ck_assert_double_gt(vmax, 0.0);
    ck_assert_double_lt(trap, 1e-8 * vmax);
    ck_assert_double_lt(cen, 2e-3 * vmax);
}
END_TEST

/* ---- points that have not settled (issue 22) ------------------------------------------ */

/* The metrics of the rows of the run's window (s->win, in time order after the run) in [a, b]. */
static void window_of(const lce_osc_rec *r, const lce_params *p, double a, double b, lce_osc *m)
{
    int i0 = 0, i1 = (int)r->n;
    while (i0 < r->n && r->t[i0] < a - 1e-9) i0++;
    while (i1 > i0 && r->t[i1 - 1] > b + 1e-9) i1--;
    lce_osc_opts oo;
    lce_osc_defaults(&oo, p->L);
    oo.dissipative = 1;
    oo.period_err = lce_split_period_steps(p, p->dt);   /* as the run states it (split_window.c) */
    ck_assert_int_eq(lce_osc_analyze(&oo, i1 - i0, r->t + i0, r->y + i0, r->wl + i0, r->wd + i0, r->ek + i0, m),
                     LCE_OK);
}

/* A point of oscill_sustained run to t_long: the metrics of the window [t_at - W, t_at]
 * (what a run with t_end = t_at says) against the truth of the long run: the limit =
 * the amplitude over its last W; the settle time = the first end t of a window
 * [t - W, t] (t on a 0.25-s grid) from which every later window is settled. */
static void unsettled_point(const char *alpha, const char *J, double t_at, double W, double t_long,
                            lce_osc_state want)
{
    lce_params p;
    load(&p, "oscill_sustained");
    set(&p, alpha);
    set(&p, J);
    set(&p, "dt_shape=0");
    char kv[64];
    snprintf(kv, sizeof kv, "t_end=%.17g", t_long);
    set(&p, kv);
    snprintf(kv, sizeof kv, "metrics_window=%.17g", (t_long - t_at + W) / t_long);
    set(&p, kv);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    rm_tmp();
    const lce_osc_rec *r = s->win;
    ck_assert_int_eq(r->dropped, 0);
    lce_osc m, end;
    window_of(r, &p, t_at - W, t_at, &m);
    window_of(r, &p, t_long - W, t_long, &end);
    double ts = NAN;
    for (double t = t_long; t >= t_at; t -= 0.25) {
        lce_osc w;
        window_of(r, &p, t - W, t, &w);
        if (!lce_osc_settled(w.state)) break;
        ts = t;
    }
    fprintf(stderr, "oscill_sustained %s %s at %g s (window %g s): %s, amplitude %.6e +- %.1e m heading to "
            "%.6e +- %.1e m, settled at %.2f s (envelope rate %.4f/s); the run to %g s: %s, %.6e m, "
            "settled from %.2f s: limit off by %.2e m (%.2f of the stated), settle time off by %.2f s "
            "(%.0f%% of the time left)\n", alpha, J, t_at, W, lce_osc_state_name(m.state), m.amp_m, m.amp_err_m,
            m.amp_limit_m, m.amp_limit_err_m, m.settle_s, m.env_rate_per_s, t_long,
            lce_osc_state_name(end.state), end.amp_m, ts, m.amp_limit_m - end.amp_m,
            fabs(m.amp_limit_m - end.amp_m) / m.amp_limit_err_m, m.settle_s - ts,
            100 * fabs(m.settle_s - ts) / (ts - t_at));
    ck_assert_int_eq(m.state, want);
    ck_assert(!lce_osc_settled(m.state));
    ck_assert_int_eq(end.state, LCE_OSC_LIMIT_CYCLE);
    ck_assert(isfinite(ts) && ts > t_at);
    ck_assert_double_le(fabs(m.amp_limit_m - end.amp_m), m.amp_limit_err_m);
    ck_assert_double_lt(m.amp_limit_err_m, 0.5 * fabs(m.amp_limit_m - m.amp_m));   /* it says something */
    ck_assert_double_le(fabs(m.settle_s - ts), 0.25 * (ts - t_at));
    /* settled, one window before the end: the cycle's amplitude (amp_limit) and the
     * frequency within their stated errors of the end's (the frequency's as the run
     * states it, with the steps' period error) */
    lce_osc pre;
    window_of(r, &p, t_long - 2 * W, t_long - W, &pre);
    fprintf(stderr, "  settled window [%g, %g] s: %s, cycle %.7e +- %.1e m, %.6f +- %.1e Hz; the end's %.7e m, "
            "%.6f Hz\n", t_long - 2 * W, t_long - W, lce_osc_state_name(pre.state), pre.amp_limit_m,
            pre.amp_limit_err_m, pre.freq_Hz, pre.freq_err_Hz, end.amp_m, end.freq_Hz);
    ck_assert_int_eq(pre.state, LCE_OSC_LIMIT_CYCLE);
    ck_assert_double_le(fabs(pre.amp_limit_m - end.amp_m), pre.amp_limit_err_m);
    ck_assert_double_le(fabs(pre.freq_Hz - end.freq_Hz), pre.freq_err_Hz);
    lce_split_free(s);
}

START_TEST(approach_from_above_is_not_settled)
{
    /* issue 22: at 10 s this point said "decaying 0.422 mm"; run for 60 s it is a limit
     * cycle of 0.402 mm at 18.75 Hz (stability: the equilibrium is unstable there) */
    unsettled_point("alpha=1.2537", "J=5848", 10.0, 2.0, 30.0, LCE_OSC_APPROACHING_CYCLE);
}
END_TEST

START_TEST(growth_toward_a_cycle_is_not_settled)
{
    /* growing at 20 s (0.440 mm), the cycle 0.4627 mm */
    unsettled_point("alpha=1.5708", "J=3162.28", 20.0, 4.0, 48.0, LCE_OSC_GROWING);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("sustained");
    TCase *c = tcase_create("limit cycle");
    tcase_set_timeout(c, 300);
    tcase_add_test(c, two_starts_one_limit_cycle_light_work_equals_dissipation);
    tcase_add_test(c, tip_vy_is_the_tip_velocity);
    tcase_add_test(c, approach_from_above_is_not_settled);
    tcase_add_test(c, growth_toward_a_cycle_is_not_settled);
    suite_add_tcase(s, c);
    return s;
}

int main(void)
{
    return check_run(suite());
}
