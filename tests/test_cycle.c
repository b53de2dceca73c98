/* test_cycle.c -- periodic orbits by shooting (cycle.h; docs/cycle.md) on the limit-cycle
 * scene (data/oscill_sustained.scene):
 *   - the solved orbit is a fixed point of the period map, checked by an independent map
 *     of the unscaled state; the phase condition holds; the light's work per period
 *     equals the dissipation (the ledger: a conservation law on a periodic orbit);
 *   - at J = 1e4 (3.7 J_c, settles fast) against a 12-s time run of the same step dt =
 *     T/N from the scene's start: frequency within 1e-5, amplitude within 1e-3 (the
 *     250-s run at J = 3000, 1.1 J_c, is in docs/cycle.md: 5e-10 and 3e-7);
 *   - near onset (J = 3000): the frequency is the Hopf frequency of lce_stab_find, the
 *     amplitude grows linearly from J_c (J = 3000 and 3300 against a (J - J_c)), and the
 *     leading non-trivial multiplier is the decay per period of a perturbed orbit's
 *     amplitude in a time run, and exp(-sigma T) of the equilibrium's growth rate sigma;
 *   - a branch J = 2900 .. 3000 by continuation: every point, its last one the cycle
 *     solved from its own warm-up;
 *   - bad input: pulsed light, decay = off, inertia = off, adapt = on name their key; a
 *     start below onset is no cycle (LCE_ENEWTON, the message says why). */
#define _XOPEN_SOURCE 700   /* M_PI */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cycle.h"
#include "lce_alloc.h"
#include "lce_error.h"
#include "split.h"
#include "stability.h"
#include "util_check.h"
#include "util_scene.h"

static void scene(lce_params *p, double J)
{
    char kv[64];
    load(p, "oscill_sustained");
    snprintf(kv, sizeof kv, "J=%.17g", J);
    set(p, kv);
}

static lce_cycle *solved(const lce_params *p, lce_cycle_result *r)
{
    char err[1024];
    int rc;
    lce_cycle *c = lce_cycle_alloc(p, NULL, &rc);
    ck_assert_ptr_nonnull(c);
    ck_assert_msg(lce_cycle_warm(c, 0.0, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_cycle_solve(c, err, sizeof err) == LCE_OK, "%s", err);
    lce_cycle_get(c, r);
    return c;
}

/* half range (parabola-refined extremes) and frequency (upward crossings of the mean)
 * of the samples y[0..n-1] at step dt over the last `periods` periods of length T */
static void measure(const double *y, long n, double dt, double T, int periods, double *amp, double *freq)
{
    long m = (long)(periods * T / dt), from = n - m;
    double mean = 0.0;
    for (long k = from; k < n; k++) mean += y[k];
    mean /= (double)m;
    double first = -1.0, last = -1.0, hi = -INFINITY, lo = INFINITY;
    int K = -1;
    for (long k = from + 1; k < n - 1; k++) {
        if (y[k - 1] < mean && y[k] >= mean) {
            double t = dt * ((double)(k - 1) + (mean - y[k - 1]) / (y[k] - y[k - 1]));
            if (first < 0.0) first = t;
            last = t;
            K++;
        }
        double den = y[k - 1] - 2.0 * y[k] + y[k + 1];
        double e = den != 0.0 ? y[k] - 0.125 * (y[k + 1] - y[k - 1]) * (y[k + 1] - y[k - 1]) / den : y[k];
        if (k >= n - (long)(T / dt) - 2) {
            if (y[k] >= y[k - 1] && y[k] >= y[k + 1]) hi = fmax(hi, e);
            if (y[k] <= y[k - 1] && y[k] <= y[k + 1]) lo = fmin(lo, e);
        }
    }
    *amp = 0.5 * (hi - lo);
    *freq = K / (last - first);
}

START_TEST(test_fixed_point_and_time_run)
{
    lce_params p;
    scene(&p, 1e4);
    lce_cycle_result r;
    lce_cycle *c = solved(&p, &r);
    ck_assert_msg(r.residual <= 1e-6, "residual %g", r.residual);
    ck_assert_msg(fabs(r.phase) <= 1e-9, "phase %g", r.phase);
    ck_assert_int_eq(r.n_steps % 2, 1);
    ck_assert_double_eq_tol(r.dt * r.n_steps, r.T, 1e-15);
    /* independently: one map of the unscaled solved state */
    int n;
    double T;
    double *x = lce_cycle_x(c, &n, &T), *Px = malloc((size_t)n * sizeof *Px), *x0 = malloc((size_t)n * sizeof *x0);
    memcpy(x0, x, (size_t)n * sizeof *x0);
    ck_assert_int_eq(lce_cycle_map(c, x0, T, Px), LCE_OK);
    double d = 0.0, big = 0.0;
    for (int i = 0; i < n; i++) {
        d = fmax(d, fabs(Px[i] - x0[i]));
        big = fmax(big, fabs(x0[i]));
    }
    printf("J = 1e4: %d unknowns, N = %d, |P(x) - x| = %.3g of |x| %.3g; phase %.3g; freq %.10g Hz, amp %.10g m\n", n,
           r.n_steps, d, big, r.phase, r.freq, r.tip_amp);
    ck_assert_msg(d <= 1e-6 * big, "P(x*) - x* = %g", d);
    /* the ledger over one period */
    printf("W_light %.9g J, W_diss %.9g J per period\n", r.W_light, r.W_diss);
    ck_assert(r.W_light > 0.0);
    ck_assert_double_eq_tol(r.W_light, r.W_diss, 1e-5 * r.W_diss);
    /* a time run of the same step from the scene's start, 12 s */
    lce_params q = p;
    char kv[64];
    snprintf(kv, sizeof kv, "dt=%.17g", r.dt);
    set(&q, kv);
    lce_split *s = lce_split_alloc(&q, NULL);
    ck_assert_ptr_nonnull(s);
    const long ns = (long)(12.0 / r.dt);
    double *y = malloc((size_t)ns * sizeof *y), v[32];
    for (long k = 0; k < ns; k++) {
        ck_assert_int_eq(lce_split_step(s, r.dt, k == 0), LCE_OK);
        lce_split_accept(s, r.dt);
        lce_split_history_values(s, r.dt, v);
        y[k] = v[2];
    }
    double amp, freq;
    measure(y, ns, r.dt, r.T, 30, &amp, &freq);
    printf("time run 12 s: freq %.10g Hz (%.2g), amp %.10g m (%.2g)\n", freq, fabs(freq / r.freq - 1.0), amp,
           fabs(amp / r.tip_amp - 1.0));
    ck_assert_msg(fabs(freq / r.freq - 1.0) < 1e-5, "freq %g vs %g", freq, r.freq);
    ck_assert_msg(fabs(amp / r.tip_amp - 1.0) < 1e-3, "amp %g vs %g", amp, r.tip_amp);
    free(y);
    free(Px);
    free(x0);
    lce_split_free(s);
    lce_cycle_free(c);
}
END_TEST

START_TEST(test_onset)
{
    char err[1024];
    lce_params p;
    scene(&p, 3000.0);
    /* the Hopf point */
    static lce_stab_find_result fr;
    lce_stab_find_opts fo;
    lce_stab_find_defaults(&fo);
    snprintf(fo.key, sizeof fo.key, "J");
    fo.lo = 2000.0;
    fo.hi = 3000.0;
    fo.points = 4;
    ck_assert_msg(lce_stab_find(&p, &fo, &fr, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_ge(fr.n_cross, 1);
    const double Jc = fr.crit[0], fc = fr.crit_freq[0];
    lce_cycle_result r, r2;
    lce_cycle *c = solved(&p, &r);
    ck_assert_msg(lce_cycle_floquet(c, err, sizeof err) == LCE_OK, "%s", err);
    lce_cycle_get(c, &r);
    printf("J_c %.6g W/m^2 at %.8g Hz; J = 3000: %.8g Hz, amp %.6g m; multipliers: trivial %.6f (flow %.2g)",
           Jc, fc, r.freq, r.tip_amp, r.mu_re[0], r.flow_err);
    for (int k = 1; k < r.n_mu && k < 6; k++) printf(", %.5f%+.5fi", r.mu_re[k], r.mu_im[k]);
    printf("; max %.6f, %d ringing\n", r.mu_max, r.n_ringing);
    ck_assert_msg(r.trivial_err < 0.02 && r.flow_err < 0.01, "trivial %g flow %g", r.trivial_err, r.flow_err);
    ck_assert_int_eq(r.stable, 1);
    /* the leading non-trivial real multiplier: the amplitude's */
    double mu2 = NAN;
    for (int k = 1; k < r.n_mu; k++)
        if (r.mu_re[k] > 0.0 && r.mu_im[k] == 0.0) { mu2 = r.mu_re[k]; break; }
    /* against exp(-sigma T), sigma the equilibrium's growth rate here (a linear growth law
     * a' = sigma a - k a^2 gives the cycle's amplitude multiplier exp(-sigma T)) */
    lce_stab *st = lce_stab_alloc(&p, NULL);
    ck_assert_ptr_nonnull(st);
    ck_assert_int_eq(lce_stab_steady(st, NULL, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_stab_linearize(st, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_stab_eigen(st, 0, 2), LCE_OK);
    const double sigma = lce_stab_modes(st)[0].re;
    lce_stab_free(st);
    /* against a time run from the orbit with every state value 1 % larger */
    int n;
    double T;
    double *x = lce_cycle_x(c, &n, &T), *xp = malloc((size_t)n * sizeof *xp);
    for (int i = 0; i < n; i++) xp[i] = 1.01 * x[i];
    const int per = 260, N = r.n_steps;
    double *tip = malloc((size_t)per * N * sizeof *tip), a[260];
    ck_assert_int_eq(lce_cycle_run(c, xp, T, per, tip), LCE_OK);
    for (int k = 0; k < per; k++) {
        double hi = -INFINITY, lo = INFINITY;   /* extremes refined by parabolas */
        for (int i = 1; i < N - 1 && k * N + i + 1 < per * N; i++) {
            const double *q = tip + k * N + i;
            double den = q[-1] - 2.0 * q[0] + q[1];
            double e = den != 0.0 ? q[0] - 0.125 * (q[1] - q[-1]) * (q[1] - q[-1]) / den : q[0];
            if (q[0] >= q[-1] && q[0] >= q[1]) hi = fmax(hi, e);
            if (q[0] <= q[-1] && q[0] <= q[1]) lo = fmin(lo, e);
        }
        a[k] = 0.5 * (hi - lo);
    }
    /* decay of a_k - a* from period 160 (the other modes gone: measured, the ratio per
     * period settles after ~100) to 260: log-linear fit */
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (int k = 160; k < per; k++) {
        double yk = log(fabs(a[k] - r.tip_amp));
        sx += k; sy += yk; sxx += (double)k * k; sxy += k * yk; m++;
        if (k % 20 == 0) printf("  period %d: a - a* = %.4g m\n", k, a[k] - r.tip_amp);
    }
    const double mu_run = exp((m * sxy - sx * sy) / (m * sxx - sx * sx));
    printf("amplitude multiplier: Arnoldi %.5f, perturbed time run %.5f, exp(-sigma T) %.5f (sigma %.4g 1/s)\n", mu2,
           mu_run, exp(-sigma * r.T), sigma);
    ck_assert_msg(fabs(mu2 - mu_run) < 5e-4, "Arnoldi %g vs run %g", mu2, mu_run);
    ck_assert_msg(fabs(mu_run - exp(-sigma * r.T)) < 1e-3, "run %g vs exp(-sigma T) %g", mu_run, exp(-sigma * r.T));
    free(tip);
    free(xp);
    /* the growth law (docs/stability.md, the bifurcation of this scene: 150-s time runs at
     * dt = 5e-4): A/L = 0.04216 at J = 2900; A/(J - J_c) falls slowly from 2.67e-4 L per
     * W/m^2 at J_c + 0.5 % (linear from J_c, not a square root) */
    const double Js[1] = {2900.0}, Aref[1] = {0.04216};
    lce_cycle_result rj[1];
    for (int q = 0; q < 1; q++) {
        lce_params p2;
        scene(&p2, Js[q]);
        lce_cycle *c2 = solved(&p2, &rj[q]);
        lce_cycle_free(c2);
        const double A = rj[q].tip_amp / p.L;
        printf("J = %g: A = %.6f L (time runs %.5f: %.2g), A/(J - J_c) = %.4g L per W/m^2, %.8g Hz\n", Js[q], A, Aref[q],
               fabs(A / Aref[q] - 1.0), A / (Js[q] - Jc), rj[q].freq);
        ck_assert_msg(fabs(A / Aref[q] - 1.0) < 1e-3, "A %g vs %g", A, Aref[q]);
    }
    r2 = rj[0];
    const double s29 = rj[0].tip_amp / p.L / (2900.0 - Jc), s30 = r.tip_amp / p.L / (3000.0 - Jc);
    printf("A/(J - J_c): %.5g at 2900, %.5g at 3000 (ratio %.4f; a square root: %.4f)\n", s29, s30, s30 / s29,
           sqrt((2900.0 - Jc) / (3000.0 - Jc)));
    ck_assert_msg(s30 / s29 > 0.9 && s30 / s29 < 1.0, "A/(J - J_c) %g -> %g", s29, s30);
    /* the branch leaves J_c at the Hopf frequency: the frequencies at 2900 and 3000
     * extrapolated to J_c, each taken back from the trapezoid step's (tan(w_d dt/2) = w dt/2:
     * the stability analysis is the semi-discrete system's, without the step's 3e-4) */
    const double w1 = 2.0 / r2.dt * tan(M_PI * r2.freq * r2.dt), w2 = 2.0 / r.dt * tan(M_PI * r.freq * r.dt);
    const double f1 = w1 / (2.0 * M_PI), f2 = w2 / (2.0 * M_PI), f0 = f1 - (f2 - f1) / 100.0 * (2900.0 - Jc);
    printf("frequency (step removed) %.8g, %.8g Hz; at J_c %.8g Hz, Hopf %.8g Hz (%.2g)\n", f1, f2, f0, fc,
           fabs(f0 / fc - 1.0));
    ck_assert_msg(fabs(f0 / fc - 1.0) < 2e-5, "frequency at J_c %g vs Hopf %g", f0, fc);
    lce_cycle_free(c);
}
END_TEST

START_TEST(test_branch)
{
    /* J = 2900 .. 3000 by continuation: every point converges, the amplitude rises, and
     * the last point is the cycle solved from its own warm-up (a different start) */
    char err[1024];
    lce_params p;
    scene(&p, 3000.0);
    static lce_cycle_branch b;
    lce_cycle_branch_opts bo;
    lce_cycle_branch_defaults(&bo);
    snprintf(bo.key, sizeof bo.key, "J");
    bo.lo = 2900.0;
    bo.hi = 3000.0;
    bo.ds = 25.0;
    ck_assert_msg(lce_cycle_continue(&p, NULL, &bo, &b, err, sizeof err) == LCE_OK, "%s", err);
    printf("branch: %d points, %d maps, note '%s'\n", b.n, b.maps, b.note);
    ck_assert_msg(b.note[0] == '\0', "%s", b.note);
    ck_assert_double_eq_tol(b.pt[b.n - 1].key, 3000.0, 1e-9);
    for (int k = 1; k < b.n; k++) ck_assert(b.pt[k].r.tip_amp > b.pt[k - 1].r.tip_amp);
    lce_cycle_result r;
    lce_cycle *c = solved(&p, &r);
    const double da = fabs(b.pt[b.n - 1].r.tip_amp / r.tip_amp - 1.0), df = fabs(b.pt[b.n - 1].r.freq / r.freq - 1.0);
    printf("J = 3000 by continuation against its own warm start: amplitude %.2g, frequency %.2g\n", da, df);
    ck_assert_msg(da < 1e-4 && df < 1e-7, "amp %g freq %g", da, df);
    lce_cycle_free(c);
}
END_TEST

START_TEST(test_alloc_failure)
{
    /* every allocation of lce_cycle_alloc failing in turn: NULL, LCE_ENOMEM, nothing left */
    lce_params p;
    scene(&p, 1e4);
    const long live0 = lce_alloc_live();
    long k;
    for (k = 1;; k++) {
        lce_alloc_fail_at(k);
        int rc = 12345;
        lce_cycle *c = lce_cycle_alloc(&p, NULL, &rc);
        const long calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        if (c) {
            ck_assert_int_eq(rc, LCE_OK);
            ck_assert(calls < k);
            lce_cycle_free(c);
            ck_assert_int_eq(lce_alloc_live(), live0);
            break;
        }
        ck_assert_int_eq(rc, LCE_ENOMEM);
        ck_assert_int_eq(lce_alloc_live(), live0);
    }
    printf("lce_cycle_alloc: %ld allocations, each failing unwinds\n", k - 1);
    ck_assert_int_gt(k, 20);
}
END_TEST

START_TEST(test_bad_input)
{
    const char *bad[][2] = {{"pulse_on=0.1", "pulse_off"}, {"decay=off", "decay"}, {"inertia=off", "inertia"},
                            {"adapt=on", "adapt"}};
    for (int k = 0; k < 4; k++) {
        lce_params p;
        scene(&p, 1e4);
        set(&p, bad[k][0]);
        if (k == 0) set(&p, "pulse_off=0.1");
        char err[1024] = "";
        ck_assert_int_eq(lce_cycle_applies(&p, err, sizeof err), LCE_EPARSE);
        ck_assert_msg(strstr(err, bad[k][1]) != NULL, "%s", err);
        printf("%s: %s\n", bad[k][0], err);
    }
    /* below onset: no cycle */
    lce_params p;
    scene(&p, 1500.0);
    lce_cycle_opts o;
    lce_cycle_defaults(&o);
    o.newton_max = 4;
    lce_cycle *c = lce_cycle_alloc(&p, &o, NULL);
    ck_assert_ptr_nonnull(c);
    char err[1024];
    ck_assert_int_eq(lce_cycle_warm(c, 0.0, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_cycle_solve(c, err, sizeof err), LCE_ENEWTON);
    printf("J = 1500: %s\n", err);
    ck_assert(strstr(err, "equilibrium") || strstr(err, "Newton"));
    lce_cycle_free(c);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("cycle");
    TCase *tc = tcase_create("cycle");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_fixed_point_and_time_run);
    tcase_add_test(tc, test_onset);
    tcase_add_test(tc, test_branch);
    tcase_add_test(tc, test_alloc_failure);
    tcase_add_test(tc, test_bad_input);
    suite_add_tcase(su, tc);
    return check_run(su);
}
