/* test_faults.c -- failure injection into the staggered step and the time loop (issue 7,
 * "Divergence and faults"): a stage that produces NaN, a Newton that cannot converge,
 * a split that cannot confirm convergence (allocation failure: test_alloc.c).  Each must
 * be detected, reported with the stage, t and residual, leave the accepted state
 * untouched (the step is rejected), and at run level be retried with dt/2 down to dt_min
 * and then stop with the error and the partial output only. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "split.h"
#include "util_check.h"
#include "util_scene.h"

/* Rows of DIR/NAME (excluding the header); each must end in '\n' and have ncol fields.
 * Returns the row count, the first column of the last row in *t_last. */
static int count_rows(const char *dir, const char *name, int ncol, double *t_last)
{
    char path[512], line[16384];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "r");
    ck_assert_msg(f != NULL, "no %s", path);
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        size_t len = strlen(line);
        ck_assert_msg(len > 0 && line[len - 1] == '\n', "%s: incomplete row %d", name, n);
        if (line[0] == '#') continue;
        int fields = 1;
        for (size_t k = 0; k < len; k++) fields += line[k] == '\t';
        ck_assert_msg(fields == ncol, "%s row %d has %d fields, want %d", name, n, fields, ncol);
        *t_last = strtod(line, NULL);
        n++;
    }
    fclose(f);
    return n;
}

/* Snapshot of the accepted rod state. */
typedef struct { double x[64], y[64], th[64], fx[64]; double E; } snap;

static void take(const lce_split *s, snap *a)
{
    int nn = s->n_s + 1;
    ck_assert_int_le(nn, 64);
    memcpy(a->x, s->rod->x, (size_t)nn * sizeof(double));
    memcpy(a->y, s->rod->y, (size_t)nn * sizeof(double));
    memcpy(a->th, s->rod->theta, (size_t)nn * sizeof(double));
    memcpy(a->fx, s->rod->fx, (size_t)s->n_s * sizeof(double));
    a->E = s->rod->E_kin + s->rod->E_el;
}

static void assert_same(const lce_split *s, const snap *a, const char *what)
{
    snap b;
    take(s, &b);
    int nn = s->n_s + 1;
    ck_assert_msg(memcmp(a->x, b.x, (size_t)nn * sizeof(double)) == 0, "%s: x changed", what);
    ck_assert_msg(memcmp(a->y, b.y, (size_t)nn * sizeof(double)) == 0, "%s: y changed", what);
    ck_assert_msg(memcmp(a->th, b.th, (size_t)nn * sizeof(double)) == 0, "%s: theta changed", what);
}

/* Two identical splits, both one step in; the second gets poisoned. */
static void two_splits(lce_params *p, double dt, lce_split **ref, lce_split **bad)
{
    *ref = lce_split_alloc(p, NULL);
    *bad = lce_split_alloc(p, NULL);
    ck_assert_ptr_nonnull(*ref);
    ck_assert_ptr_nonnull(*bad);
    ck_assert_int_eq(lce_split_step(*ref, dt, 1), LCE_OK);
    lce_split_accept(*ref, dt);
    ck_assert_int_eq(lce_split_step(*bad, dt, 1), LCE_OK);
    lce_split_accept(*bad, dt);
}

/* After the failure has been repaired, the poisoned split steps exactly like the clean
 * one: the failed attempt left nothing behind. */
static void assert_recovers(lce_split *ref, lce_split *bad, double dt)
{
    ck_assert_int_eq(lce_split_step(ref, dt, 0), LCE_OK);
    lce_split_accept(ref, dt);
    ck_assert_int_eq(lce_split_step(bad, dt, 0), LCE_OK);
    lce_split_accept(bad, dt);
    int n = ref->n_s;
    double L = ref->p->L;
    double d = fmax(fabs(ref->rod->x[n] - bad->rod->x[n]), fabs(ref->rod->y[n] - bad->rod->y[n]));
    ck_assert_msg(d <= 1e-12 * L, "tip after recovery differs by %.3g m", d);
    ck_assert_double_eq(ref->t, bad->t);
}

/* ---- NaN from a stage ------------------------------------------------------------------ */

START_TEST(nan_in_photochemistry_is_detected_and_rejected)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=8");
    set(&p, "n_z=4");
    const double dt = 0.05;
    lce_split *ref, *s;
    two_splits(&p, dt, &ref, &s);
    snap a;
    take(s, &a);
    double t = s->t;
    long steps = s->st.steps;
    int k = 2 * s->n_z + 1;
    double keep = s->ph->nc0[k];
    s->ph->nc0[k] = NAN;
    int rc = lce_split_step(s, dt, 0);
    fprintf(stderr, "nc0 poisoned: rc %d (%s), stage '%s', fail_t %.9g, residual %g\n", rc,
            lce_strerror(rc), s->fail_stage ? s->fail_stage : "(null)", s->fail_t, s->fail_res);
    ck_assert_int_eq(rc, LCE_ENAN);
    ck_assert_ptr_nonnull(s->fail_stage);
    ck_assert_str_eq(s->fail_stage, "photochemistry");
    ck_assert_double_eq_tol(s->fail_t, t + dt, 1e-12);
    /* rejected: the accepted state and the clock are untouched */
    assert_same(s, &a, "photochemistry NaN");
    ck_assert_double_eq(s->t, t);
    ck_assert_int_eq(s->st.steps, steps);
    /* the same step fails the same way again (no state was half-updated) */
    ck_assert_int_eq(lce_split_step(s, 0.5 * dt, 0), LCE_ENAN);
    ck_assert_double_eq_tol(s->fail_t, t + 0.5 * dt, 1e-12);
    assert_same(s, &a, "photochemistry NaN, second try");
    s->ph->nc0[k] = keep;
    assert_recovers(ref, s, dt);
    lce_split_free(ref);
    lce_split_free(s);
}
END_TEST

static void heat_nan(const char *model)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=8");
    set(&p, "n_z=4");
    char kv[64];
    snprintf(kv, sizeof kv, "heat_model=%s", model);
    set(&p, kv);
    const double dt = 0.05;
    lce_split *ref, *s;
    two_splits(&p, dt, &ref, &s);
    ck_assert_ptr_nonnull(s->ht);
    ck_assert_int_eq(s->ht->lumped, !strcmp(model, "lumped"));
    snap a;
    take(s, &a);
    double t = s->t;
    int k = 3 * s->n_z;
    double keep = s->ht->T_n[k];
    s->ht->T_n[k] = NAN;
    int rc = lce_split_step(s, dt, 0);
    fprintf(stderr, "T_n poisoned (%s): rc %d (%s), stage '%s', fail_t %.9g\n", model, rc, lce_strerror(rc),
            s->fail_stage ? s->fail_stage : "(null)", s->fail_t);
    ck_assert_int_eq(rc, LCE_ENAN);
    ck_assert_ptr_nonnull(s->fail_stage);
    ck_assert_str_eq(s->fail_stage, "heat");
    ck_assert_double_eq_tol(s->fail_t, t + dt, 1e-12);
    assert_same(s, &a, "heat NaN");
    ck_assert_double_eq(s->t, t);
    s->ht->T_n[k] = keep;
    assert_recovers(ref, s, dt);
    lce_split_free(ref);
    lce_split_free(s);
}

START_TEST(nan_in_heat_cn_is_detected_and_rejected) { heat_nan("cn"); }
END_TEST

START_TEST(nan_in_heat_lumped_is_detected_and_rejected) { heat_nan("lumped"); }
END_TEST

START_TEST(infinite_temperature_is_detected)
{
    /* Inf rather than NaN: the finite checks must catch both */
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=8");
    set(&p, "n_z=4");
    set(&p, "heat_model=cn");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    s->ht->T_n[0] = INFINITY;
    snap a;
    take(s, &a);
    ck_assert_int_eq(lce_split_step(s, 0.05, 1), LCE_ENAN);
    ck_assert_str_eq(s->fail_stage, "heat");
    assert_same(s, &a, "heat Inf");
    lce_split_free(s);
}
END_TEST

/* ---- Newton failure -------------------------------------------------------------------- */

START_TEST(newton_failure_is_reported_and_rejected)
{
    /* oscill (Newmark): a top layer with n_c = -100 over the first third of the beam gives
     * kappa_s ~ -1e5 /m (kappa L ~ 500 rad) there: no Newmark step from the nearly straight
     * beam can reach that in 5e-4 s; Newton must give up with its residual */
    lce_params p;
    load(&p, "oscill");
    set(&p, "n_s=12");
    set(&p, "n_z=4");
    set(&p, "adapt=off");
    set(&p, "dt=5e-4");
    const double dt = 5e-4;
    lce_split *ref, *s;
    two_splits(&p, dt, &ref, &s);
    snap a;
    take(s, &a);
    double t = s->t;
    static double keep[64 * 4];
    int nz = s->n_z, ncs = s->n_all / 3;
    for (int i = 0; i < ncs; i++) {
        keep[i] = s->ph->nc0[i * nz + nz - 1];
        s->ph->nc0[i * nz + nz - 1] = -100.0;
    }
    int rc = lce_split_step(s, dt, 0);
    fprintf(stderr, "absurd kappa_s (%.3g /m): rc %d (%s), stage '%s', fail_t %.9g, residual %.3g, "
            "newton iterations %d\n", s->kap_cs[0], rc, lce_strerror(rc),
            s->fail_stage ? s->fail_stage : "(null)", s->fail_t, s->fail_res, s->rod->newton_iters);
    ck_assert_int_eq(rc, LCE_ENEWTON);
    ck_assert_str_eq(s->fail_stage, "rod");
    ck_assert_double_eq_tol(s->fail_t, t + dt, 1e-15);
    /* the residual it reports is the one it stopped at: finite, and far above tolerance */
    ck_assert(isfinite(s->fail_res));
    ck_assert_double_gt(s->fail_res, 1e-6);
    assert_same(s, &a, "Newton failure");
    ck_assert_double_eq(s->t, t);
    for (int i = 0; i < ncs; i++) s->ph->nc0[i * nz + nz - 1] = keep[i];
    assert_recovers(ref, s, dt);
    lce_split_free(ref);
    lce_split_free(s);
}
END_TEST

START_TEST(rod_newton_failure_direct)
{
    /* the rod alone, clamped-clamped quasi-static: kappa_s = 1e9 /m on the first third
     * (kappa L = 5e6 rad) exhausts the load increments: LCE_ENEWTON, and lce_rod_reject
     * puts the accepted (straight) state back */
    lce_params p;
    load(&p, "photostress");
    set(&p, "n_s=12");
    set(&p, "n_z=4");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    double eb[12] = {0}, ks[12];
    for (int e = 0; e < 12; e++) ks[e] = e < 4 ? 1e9 : 0.0;
    snap a;
    take(s, &a);
    int rc = lce_rod_step(s->rod, 0.05, eb, ks);
    fprintf(stderr, "rod kappa_s = 1e9 on a third: rc %d, %d Newton iterations, %d load sub-steps, residual %.3g\n",
            rc, s->rod->newton_iters, s->rod->load_substeps, s->rod->residual);
    ck_assert_int_eq(rc, LCE_ENEWTON);
    ck_assert_double_gt(s->rod->residual, 1e-6);
    lce_rod_reject(s->rod);
    assert_same(s, &a, "rod reject");
    /* and a sane load afterwards solves as from a fresh start */
    for (int e = 0; e < 12; e++) ks[e] = e < 4 ? 10.0 : 0.0;
    ck_assert_int_eq(lce_rod_step(s->rod, 0.05, eb, ks), LCE_OK);
    ck_assert_double_lt(s->rod->residual, 1e-10);
    lce_split_free(s);
}
END_TEST

/* ---- run level: retry with dt/2 down to dt_min, then stop --------------------------------- */

/* Expected halvings: tries at h0, h0/2, ... while >= dt_min; the run stops when the next
 * would be below dt_min. */
static int halvings(double h0, double dt_min, double *h_last)
{
    int k = 0;
    double h = h0;
    while (h >= dt_min) { k++; *h_last = h; h *= 0.5; }
    return k;
}

START_TEST(run_with_nan_halves_to_dt_min_then_stops)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=8");
    set(&p, "n_z=4");
    set(&p, "dt_min=1e-6");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    s->ph->nc0[5] = NAN;       /* every attempt, at any dt, fails in photochemistry */
    mk_tmp();
    int rc = run_into(s, tmpdir, NULL);
    double h0 = p.adapt ? fmax(p.dt_min, 1e-2 * p.dt) : p.dt, h_last = 0;
    int k = halvings(h0, p.dt_min, &h_last);
    double t_last = -1;
    int rows = count_rows(tmpdir, "history.partial.tsv", HIST_NCOL, &t_last);
    fprintf(stderr, "run with NaN: rc %d (%s), stage '%s' at t %.6g, %ld rejected (%ld by solver, expected %d), "
            "%ld steps, %d partial rows\n", rc, lce_strerror(rc), s->fail_stage ? s->fail_stage : "(null)",
            s->fail_t, s->st.rejected_steps, s->st.rejected_solver, k, s->st.steps, rows);
    /* the stage's own code and message survive the retries */
    ck_assert_int_eq(rc, LCE_ENAN);
    ck_assert_str_eq(s->fail_stage, "photochemistry");
    ck_assert_int_eq(s->st.rejected_solver, k);
    ck_assert_int_eq(s->st.rejected_steps, k);
    ck_assert_int_eq(s->st.steps, 0);
    ck_assert_double_eq(s->t, 0.0);
    /* the last try was the smallest dt >= dt_min */
    ck_assert_double_eq_tol(s->fail_t, h_last, 1e-15);
    ck_assert_double_ge(s->fail_t, p.dt_min);
    ck_assert_double_lt(s->fail_t, 2 * p.dt_min);
    /* partial output only: the t = 0 row, complete */
    ck_assert_int_eq(rows, 1);
    ck_assert_double_eq(t_last, 0.0);
    ck_assert(!exists(tmpdir, "history.tsv"));
    ck_assert(!exists(tmpdir, "shapes.tsv") && exists(tmpdir, "shapes.partial.tsv"));
    /* the summary names the failure */
    static char buf[65536];
    ck_assert_int_gt(lce_split_summary(s, rc, buf, sizeof buf), 0);
    ck_assert_ptr_nonnull(strstr(buf, "fail_stage\tphotochemistry\n"));
    ck_assert_ptr_nonnull(strstr(buf, "fail_t\t"));
    /* and what to change (issue 11 item 5) */
    ck_assert_ptr_nonnull(strstr(buf, "fail_advice\tthe photochemistry stage gave NaN or Inf: check the inputs"));
    rm_tmp();
    lce_split_free(s);
}
END_TEST

START_TEST(run_with_split_never_converging_halves_then_stops)
{
    /* split_max = 1 can never confirm convergence (it needs two iterates) while lit */
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=8");
    set(&p, "n_z=4");
    set(&p, "split_max=1");
    set(&p, "split_tol=1e-15");
    set(&p, "dt_min=1e-6");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    int rc = run_into(s, tmpdir, NULL);
    double h0 = p.adapt ? fmax(p.dt_min, 1e-2 * p.dt) : p.dt, h_last = 0;
    int k = halvings(h0, p.dt_min, &h_last);
    double t_last = -1;
    int rows = count_rows(tmpdir, "history.partial.tsv", HIST_NCOL, &t_last);
    fprintf(stderr, "split never converging: rc %d, stage '%s' at t %.6g, residual %.3g, %ld rejected "
            "(expected %d), %d partial rows\n", rc, s->fail_stage ? s->fail_stage : "(null)", s->fail_t,
            s->fail_res, s->st.rejected_steps, k, rows);
    ck_assert_int_eq(rc, LCE_ESPLIT);
    ck_assert_str_eq(s->fail_stage, "split iteration");
    ck_assert_int_eq(s->st.rejected_steps, k);
    ck_assert_double_eq_tol(s->fail_t, h_last, 1e-15);
    /* the residual is the relative change of the last iteration: a number, > split_tol */
    ck_assert(isfinite(s->fail_res) || isinf(s->fail_res));
    ck_assert_double_gt(s->fail_res, p.split_tol);
    char adv[320];
    lce_split_advice(s, adv, sizeof adv);
    ck_assert_str_eq(adv, "the staggered iteration cannot confirm convergence with split_max = 1, "
                          "split_tol = 1e-15: raise them (defaults 30, 1e-6)");
    ck_assert_int_eq(rows, 1);
    ck_assert(!exists(tmpdir, "history.tsv"));
    rm_tmp();
    lce_split_free(s);
}
END_TEST

START_TEST(rod_failure_names_the_setting_that_cures_it)
{
    /* oscill with C_ch = 0.2 (25 times the curvature) on the energy-conserving step
     * (rho_inf = 1): the 16 graded elements whip, Newton fails at 0.48 s with every dt
     * down to dt_min.  (Whether such a whip fails is luck of the iterates: C_ch = 0.1, the
     * case before, passes since dynamic steps start with a fresh LU, and fails at
     * rho_inf = 0.75, which passed.)  The advice names n_s (from the elements' turning,
     * capped at 4 times) and dt; the run with them passes that time. */
    lce_params p;
    load(&p, "oscill");
    set(&p, "n_s=16");   /* the whip case is on 16 elements (the scene ships 20) */
    set(&p, "C_ch=0.2");
    set(&p, "rho_inf=1");
    set(&p, "t_end=1");
    set(&p, "dt_out=0.01");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    int rc = run_into(s, tmpdir, NULL);
    rm_tmp();
    char adv[320];
    lce_split_advice(s, adv, sizeof adv);
    fprintf(stderr, "oscill C_ch = 0.2: rc %d, stage '%s' at t %.4g: %s\n", rc, s->fail_stage, s->fail_t, adv);
    ck_assert_int_eq(rc, LCE_ENEWTON);
    ck_assert_str_eq(s->fail_stage, "rod");
    int n_s = 0;
    double dt = 0;
    ck_assert_int_eq(sscanf(adv, "set n_s >= %d (now 16) and dt <= %lf s (now 0.0005)", &n_s, &dt), 2);
    ck_assert_int_gt(n_s, 16);
    ck_assert_double_lt(dt, p.dt);
    lce_split_free(s);
    char kv[64];
    snprintf(kv, sizeof kv, "n_s=%d", n_s);
    set(&p, kv);
    snprintf(kv, sizeof kv, "dt=%.17g", dt);
    set(&p, kv);
    s = lce_split_alloc(&p, NULL);
    mk_tmp();
    rc = run_into(s, tmpdir, NULL);
    rm_tmp();
    fprintf(stderr, "oscill C_ch = 0.2 with n_s = %d, dt = %g: rc %d, t = %g\n", n_s, dt, rc, s->t);
    ck_assert_int_eq(rc, LCE_OK);
    lce_split_free(s);
}
END_TEST

static lce_split *bend_run(const char *split_max, const char *adapt, const char *tol, int *rc)
{
    static lce_params p[2];
    static int which;
    lce_params *q = &p[which++ & 1];
    load(q, "bend");
    set(q, "n_s=8");
    set(q, "n_z=4");
    set(q, "dt_shape=0");
    char kv[64];
    if (tol) {
        snprintf(kv, sizeof kv, "split_tol=%s", tol);
        set(q, kv);
    }
    snprintf(kv, sizeof kv, "split_max=%s", split_max);
    set(q, kv);
    snprintf(kv, sizeof kv, "adapt=%s", adapt);
    set(q, kv);
    lce_split *s = lce_split_alloc(q, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    *rc = run_into(s, tmpdir, NULL);
    if (*rc == LCE_OK) ck_assert(exists(tmpdir, "history.tsv") && !exists(tmpdir, "history.partial.tsv"));
    rm_tmp();
    return s;
}

START_TEST(run_recovers_from_split_failures_by_halving)
{
    /* split_max = 2: the steps that need a third staggered iteration (most of them at
     * dt = 0.05 while the beam bends) fail and are retried at dt/2; the adaptive step
     * grows back after each success.  The run completes with the same answer. */
    int rc_ref, rc;
    /* a tight split tolerance: with split_max = 2 the full steps while the beam bends
     * cannot confirm it (the contraction estimate after two iterations is too large
     * for 1e-12), the smaller ones can */
    lce_split *ref = bend_run("30", "on", "1e-12", &rc_ref);
    lce_split *s = bend_run("2", "on", "1e-12", &rc);
    int n = s->n_s;
    double d = hypot(s->rod->x[n] - ref->rod->x[n], s->rod->y[n] - ref->rod->y[n]);
    fprintf(stderr, "bend split_max=2: rc %d, %ld steps, %ld rejected by the solver (reference %ld steps, "
            "%ld rejected), tip difference at 30 s %.3g m\n", rc, s->st.steps, s->st.rejected_solver,
            ref->st.steps, ref->st.rejected_solver, d);
    ck_assert_int_eq(rc_ref, LCE_OK);
    ck_assert_int_eq(rc, LCE_OK);
    ck_assert_int_gt(s->st.rejected_solver, 0);
    ck_assert_int_eq(s->st.split_iters_max, 2);   /* never accepted unconverged */
    ck_assert_double_le(d, 1e-6 * s->p->L);
    lce_split_free(ref);
    lce_split_free(s);
}
END_TEST

START_TEST(fixed_step_returns_to_dt_after_a_rejection)
{
    /* adapt = off, dt = 0.05, split_max = 2: while the beam moves fast (t < ~10 s) the
     * full step needs three staggered iterations and is rejected and halved; the fixed
     * step must come back to dt as soon as it converges again (split.c doubles dt_try
     * after each accepted step, up to dt).  Stuck at the smallest halved step the run
     * took 9569 steps; coming back it ends on full steps of dt. */
    int rc;
    lce_split *s = bend_run("2", "off", "1e-9", &rc);
    fprintf(stderr, "fixed dt after rejection: rc %d, %ld steps, %ld rejected, dt_max_used %.3g, last dt %.3g\n",
            rc, s->st.steps, s->st.rejected_steps, s->st.dt_max_used, s->dt_prev);
    ck_assert_int_eq(rc, LCE_OK);
    ck_assert_double_eq_tol(s->dt_prev, 0.05, 1e-9);     /* the last steps are full steps */
    ck_assert_int_lt(s->st.steps, 9569 / 4);
    lce_split_free(s);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("faults");
    TCase *tc = tcase_create("faults");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, nan_in_photochemistry_is_detected_and_rejected);
    tcase_add_test(tc, nan_in_heat_cn_is_detected_and_rejected);
    tcase_add_test(tc, nan_in_heat_lumped_is_detected_and_rejected);
    tcase_add_test(tc, infinite_temperature_is_detected);
    tcase_add_test(tc, newton_failure_is_reported_and_rejected);
    tcase_add_test(tc, rod_newton_failure_direct);
    tcase_add_test(tc, run_with_nan_halves_to_dt_min_then_stops);
    tcase_add_test(tc, run_with_split_never_converging_halves_then_stops);
    tcase_add_test(tc, rod_failure_names_the_setting_that_cures_it);
    tcase_add_test(tc, run_recovers_from_split_failures_by_halving);
    tcase_add_test(tc, fixed_step_returns_to_dt_after_a_rejection);
    suite_add_tcase(su, tc);
    return check_run(su);
}
