/* main_cycle.c -- `lcebeam cycle` (part of main: it prints and returns exit statuses; the
 * work is in the cycle module, cycle.h; docs/cycle.md).
 *
 *   lcebeam cycle SCENE [--set key=value]... [--warm S] [--steps N] [--continue KEY=LO:HI]
 *                 [--out DIR] [--force]
 *
 * DIR (default out/NAME-cycle, or out/NAME-HASH-cycle when --set changes the scene) is a
 * run folder like a run's (output.h: locked, committed whole):
 *   cycle.tsv          one row: the period, frequency, tip amplitude and mean, the
 *                      leading multipliers' moduli, stable;
 *   cycle_history.tsv  the converged orbit over one period, history.tsv's columns (t
 *                      from 0 at the orbit's phase);
 *   summary.tsv        provenance, every parameter, cycle_freq_Hz, cycle_amp_m,
 *                      cycle_multiplier_max, cycle_stable, the solve's figures.
 * With --continue KEY=LO:HI: cycle.tsv one row per point of the branch (KEY first, the
 * largest multiplier, stable, Newton steps), the summary the branch's note, the events
 * between points and the Hopf point (lce_stab_find) in the range; no cycle_history.tsv.
 * Exit status: 0 done, 1 output not written, 2 bad input or the computation does not
 * apply (pulsed light, decay = off, inertia = off, adapt = on), 3 no cycle found (Newton
 * did not converge or diverged, or the start decayed to the equilibrium), 75 DIR in use.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "cycle.h"
#include "lce_error.h"
#include "main_cli.h"
#include "output.h"
#include "stability.h"

typedef struct {
    double warm;
    int steps;
    int cont;
    char key[64];
    double lo, hi;
} cyc_opts;

/* --warm S, --steps N, --continue KEY=LO:HI; --from is refused by name (not built yet) */
static int cyc_option(int argc, char **argv, int i, void *ctx)
{
    cyc_opts *o = ctx;
    if (!strcmp(argv[i], "--from")) {
        msg("cycle --from: not available in this version (the start is a warm-up time run, --warm S); see "
            "docs/cycle.md");
        return -EXIT_INPUT;
    }
    if (!strcmp(argv[i], "--continue")) {
        if (i + 1 >= argc) { msg("--continue: missing KEY=LO:HI"); return -EXIT_INPUT; }
        const char *v = argv[i + 1], *eq = strchr(v, '='), *colon = eq ? strchr(eq, ':') : NULL;
        char *end;
        if (!eq || !colon || eq == v || (size_t)(eq - v) >= sizeof o->key) {
            msg("--continue: '%s' is not KEY=LO:HI", v);
            return -EXIT_INPUT;
        }
        memcpy(o->key, v, (size_t)(eq - v));
        o->key[eq - v] = '\0';
        o->lo = strtod(eq + 1, &end);
        if (end != colon) { msg("--continue: '%s': LO is not a number", v); return -EXIT_INPUT; }
        o->hi = strtod(colon + 1, &end);
        if (*end || colon[1] == '\0') { msg("--continue: '%s': HI is not a number", v); return -EXIT_INPUT; }
        if (!(o->lo < o->hi) || !isfinite(o->lo) || !isfinite(o->hi)) {
            msg("--continue: '%s': needs LO < HI", v);
            return -EXIT_INPUT;
        }
        o->cont = 1;
        return 2;
    }
    if (strcmp(argv[i], "--warm") && strcmp(argv[i], "--steps")) return 0;
    if (i + 1 >= argc) { msg("%s: missing value", argv[i]); return -EXIT_INPUT; }
    char *end;
    if (!strcmp(argv[i], "--warm")) {
        double v = strtod(argv[i + 1], &end);
        if (*end || !(v > 0.0) || !isfinite(v) || v > 1e4) { msg("--warm: '%s' is not a time in (0, 1e4] s", argv[i + 1]); return -EXIT_INPUT; }
        o->warm = v;
    } else {
        long n = strtol(argv[i + 1], &end, 10);
        if (*end || n < 9 || n > 100000 || n % 2 == 0) {
            msg("--steps: '%s' is not an odd count in 9..100000 (odd: docs/cycle.md)", argv[i + 1]);
            return -EXIT_INPUT;
        }
        o->steps = (int)n;
    }
    return 2;
}

static double cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
           1e-6 * ru.ru_stime.tv_usec;
}

static void put_params(const lce_params *p, char *buf, size_t len, size_t *o)
{
    char v[64];
    for (int k = 0; k < lce_params_nkeys(); k++) {
        lce_params_format(p, k, v, sizeof v);
        lce_fmt_put(buf, len, o, "%s\t%s\n", lce_params_key(k), v);
    }
}

static void history_row(void *ctx, const double *v) { lce_table_row(ctx, v); }

#define NMU_OUT 6
static const char *const CYC_COLS[] = {"period", "freq", "tip_amp", "tip_mean", "mu_1", "mu_2", "mu_3",
                                       "mu_4", "mu_5", "mu_6", "stable"};

/* cycle.tsv, cycle_history.tsv, the summary lines.  Exit status. */
static int write_cycle(lce_cycle *cy, const lce_cycle_result *r, lce_out *out, char *sum, size_t len, size_t *o)
{
    lce_table tb = {0};
    int rc = lce_table_open(&tb, out, "cycle", 11, CYC_COLS);
    if (rc == LCE_OK) {
        double v[11] = {r->T, r->freq, r->tip_amp, r->tip_mean};
        for (int k = 0; k < NMU_OUT; k++) v[4 + k] = k < r->n_mu ? hypot(r->mu_re[k], r->mu_im[k]) : NAN;
        v[10] = r->stable;
        lce_table_row(&tb, v);
    }
    if (lce_table_close(&tb) != LCE_OK || rc != LCE_OK) return EXIT_IO;
    const char *const *cols;
    int nc = lce_split_history_cols(&cols);
    lce_table hist = {0};
    rc = lce_table_open(&hist, out, "cycle_history", nc, cols);
    if (rc == LCE_OK) rc = lce_cycle_orbit(cy, history_row, &hist);
    if (lce_table_close(&hist) != LCE_OK || rc != LCE_OK) return rc == LCE_EIO || rc == LCE_OK ? EXIT_IO : EXIT_SOLVER;
    lce_fmt_put(sum, len, o, "cycle_freq_Hz\t%.17g\ncycle_period_s\t%.17g\ncycle_amp_m\t%.17g\ncycle_mean_m\t%.17g\n",
        r->freq, r->T, r->tip_amp, r->tip_mean);
    lce_fmt_put(sum, len, o, "cycle_multiplier_max\t%.9g\ncycle_stable\t%s\n", r->mu_max,
        r->stable < 0 ? "undetermined (the multipliers fail their checks: cycle_trivial_err, cycle_multiplier_check)"
                      : r->stable ? "yes" : "no");
    lce_fmt_put(sum, len, o, "cycle_multiplier_trivial\t%.9g\ncycle_trivial_err\t%.3g\ncycle_flow_err\t%.3g\n",
        r->n_mu ? r->mu_re[0] : NAN, r->trivial_err, r->flow_err);
    for (int k = 0; k < r->n_mu; k++)
        lce_fmt_put(sum, len, o, "cycle_mu_%d\t%.9g%+.9gi\n", k + 1, r->mu_re[k], r->mu_im[k]);
    lce_fmt_put(sum, len, o, "cycle_ringing_multipliers\t%d\ncycle_multiplier_check\t%.3g\n", r->n_ringing, r->mu_check);
    lce_fmt_put(sum, len, o, "cycle_steps\t%d\ncycle_dt_s\t%.17g\ncycle_unknowns\t%d\n", r->n_steps, r->dt, r->unknowns);
    lce_fmt_put(sum, len, o, "cycle_residual\t%.3g\ncycle_phase\t%.3g\ncycle_newton_iters\t%d\ncycle_krylov\t%d\n"
        "cycle_period_maps\t%d\n", r->residual, r->phase, r->newton_iters, r->krylov, r->maps);
    lce_fmt_put(sum, len, o, "cycle_W_light_J\t%.9g\ncycle_W_diss_J\t%.9g\n", r->W_light, r->W_diss);
    return 0;
}

/* --continue: cycle.tsv one row per branch point, the events and the Hopf point into the
 * summary.  Exit status. */
static int write_branch(const cyc_opts *co, const lce_cycle_branch *b, const lce_stab_find_result *hf, lce_out *out,
                        char *sum, size_t len, size_t *o)
{
    const char *cols[] = {co->key, "period", "freq", "tip_amp", "tip_mean", "mu_1", "mu_2", "mu_3", "mu_4",
                          "mu_5", "mu_6", "mu_max", "stable", "newton_iters"};
    lce_table tb = {0};
    int rc = lce_table_open(&tb, out, "cycle", 14, cols);
    for (int k = 0; rc == LCE_OK && k < b->n; k++) {
        const lce_cycle_result *r = &b->pt[k].r;
        double v[14] = {b->pt[k].key, r->T, r->freq, r->tip_amp, r->tip_mean};
        for (int q = 0; q < NMU_OUT; q++) v[5 + q] = q < r->n_mu ? hypot(r->mu_re[q], r->mu_im[q]) : NAN;
        v[11] = r->mu_max;
        v[12] = r->stable;
        v[13] = r->newton_iters;
        lce_table_row(&tb, v);
    }
    if (lce_table_close(&tb) != LCE_OK || rc != LCE_OK) return EXIT_IO;
    lce_fmt_put(sum, len, o, "continue_key\t%s\ncontinue_lo\t%.17g\ncontinue_hi\t%.17g\nbranch_points\t%d\n", co->key,
        co->lo, co->hi, b->n);
    lce_fmt_put(sum, len, o, "branch_method\tnatural-parameter continuation, each point from the last (not "
        "pseudo-arclength: a fold ends the branch)\nbranch_period_maps\t%d\nbranch_note\t%s\n", b->maps,
        b->note[0] ? b->note : "reached HI");
    if (hf && hf->n_cross)
        lce_fmt_put(sum, len, o, "hopf_%s\t%.17g\nhopf_freq_Hz\t%.17g\n", co->key, hf->crit[0], hf->crit_freq[0]);
    lce_fmt_put(sum, len, o, "branch_events\t%d\n", b->n_ev);
    for (int k = 0; k < b->n_ev; k++) {
        const lce_cycle_event *e = &b->ev[k];
        const char *what = e->kind == 1 ? "fold (a real multiplier through +1)"
                         : e->kind == -1 ? "period doubling (through -1)" : "torus (a complex pair through |mu| = 1)";
        lce_fmt_put(sum, len, o, "event_%d\t%s at %s = %.9g (%.6g Hz), between points %d and %d\n", k + 1, what,
            co->key, e->key, e->freq, e->after - 1, e->after);
        msg("%s at %s = %.9g", what, co->key, e->key);
    }
    if (b->n) {
        const lce_cycle_result *r = &b->pt[b->n - 1].r;
        lce_fmt_put(sum, len, o, "cycle_freq_Hz\t%.17g\ncycle_amp_m\t%.17g\ncycle_multiplier_max\t%.9g\ncycle_stable\t%s\n",
            r->freq, r->tip_amp, r->mu_max, r->stable < 0 ? "undetermined" : r->stable ? "yes" : "no");
    }
    return 0;
}

static int cmd_branch(int argc, char **argv, const lce_params *p, const lce_params *base, const run_opts *ro,
                      const cyc_opts *co, const lce_cycle_opts *o, time_t start, double c0)
{
    char err[2048], dir[4096];
    static lce_cycle_branch b;
    static lce_stab_find_result hf;
    lce_cycle_branch_opts bo;
    lce_cycle_branch_defaults(&bo);
    snprintf(bo.key, sizeof bo.key, "%s", co->key);
    bo.lo = co->lo;
    bo.hi = co->hi;
    int rc = lce_cycle_continue(p, o, &bo, &b, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s: %s", p->file, err);
        return rc == LCE_EPARSE ? EXIT_INPUT : rc == LCE_ENOMEM ? EXIT_IO : EXIT_SOLVER;
    }
    /* the Hopf point in the range (for the diagram) */
    lce_stab_find_opts fo;
    lce_stab_find_defaults(&fo);
    snprintf(fo.key, sizeof fo.key, "%s", co->key);
    fo.lo = co->lo - 0.5 * (co->hi - co->lo) > 0.0 ? co->lo - 0.5 * (co->hi - co->lo) : 0.5 * co->lo;
    fo.hi = co->hi;
    fo.points = 8;
    int have_hopf = lce_stab_find(p, &fo, &hf, err, sizeof err) == LCE_OK;
    if (ro->out) snprintf(dir, sizeof dir, "%s", ro->out);
    else {
        default_dir(p, base, dir, sizeof dir - 16);
        strcat(dir, "-cycle");
    }
    lce_out *out = NULL;
    lce_out_opts oo = {0};
    oo.force = ro->force;
    rc = lce_out_open(&out, dir, &oo, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s", err);
        return rc == LCE_EBUSY ? EXIT_BUSY : EXIT_IO;
    }
    static char sum[262144];
    size_t so = 0;
    int n = provenance(sum, sizeof sum, argc, argv, p, lce_out_run_id(out), start);
    if (n > 0) so = (size_t)n;
    put_params(p, sum, sizeof sum, &so);
    int status = write_branch(co, &b, have_hopf ? &hf : NULL, out, sum, sizeof sum, &so);
    lce_fmt_put(sum, sizeof sum, &so, "cpu_s\t%.6g\nstatus\t%s\n", cpu_seconds() - c0, status ? "failed" : "complete");
    if (so >= sizeof sum) { msg("summary.tsv: text too long"); status = status ? status : EXIT_IO; }
    if (lce_out_finish(out, sum, status == 0, err, sizeof err) != LCE_OK) {
        msg("%s", err);
        if (!status) status = EXIT_IO;
    }
    if (!status)
        msg("%s: %d cycles for %s in [%g, %g]%s%s; output in %s", p->name, b.n, co->key, co->lo, co->hi,
            b.note[0] ? ": " : "", b.note, dir);
    lce_out_close(out);
    return status;
}

int cmd_cycle(int argc, char **argv)
{
    if (argc < 3 || argv[2][0] == '-') {
        msg("cycle needs a scene file (try --help)");
        return EXIT_INPUT;
    }
    static lce_params p, base;
    run_opts ro;
    cyc_opts co = {0};
    int status = load_scene(argc, argv, 2, &p, &base, &ro, cyc_option, &co);
    if (status) return status;
    char err[2048], dir[4096];
    if (lce_cycle_applies(&p, err, sizeof err) != LCE_OK) { msg("%s", err); return EXIT_INPUT; }
    lce_cycle_opts o;
    lce_cycle_defaults(&o);
    if (co.warm > 0.0) o.t_warm = co.warm;
    if (co.steps) o.n_steps = co.steps;
    const time_t start = time(NULL);
    const double c0 = cpu_seconds();
    int rc;
    if (co.cont) return cmd_branch(argc, argv, &p, &base, &ro, &co, &o, start, c0);
    lce_cycle *cy = lce_cycle_alloc(&p, &o, &rc);
    if (!cy) {
        msg("cannot set up the cycle for %s (%s)", p.file, lce_strerror(rc));
        return rc == LCE_ENOMEM ? EXIT_IO : EXIT_INPUT;
    }
    /* the computation first: a failure touches no folder */
    rc = lce_cycle_warm(cy, 0.0, err, sizeof err);
    if (rc == LCE_OK) rc = lce_cycle_solve(cy, err, sizeof err);
    if (rc == LCE_OK) rc = lce_cycle_floquet(cy, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s: %s", p.file, err);
        lce_cycle_free(cy);
        return rc == LCE_ENOMEM ? EXIT_IO : EXIT_SOLVER;
    }
    lce_cycle_result r;
    lce_cycle_get(cy, &r);
    if (ro.out) snprintf(dir, sizeof dir, "%s", ro.out);
    else {
        default_dir(&p, &base, dir, sizeof dir - 16);
        strcat(dir, "-cycle");
    }
    lce_out *out = NULL;
    lce_out_opts oo = {0};
    oo.force = ro.force;
    rc = lce_out_open(&out, dir, &oo, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s", err);
        lce_cycle_free(cy);
        return rc == LCE_EBUSY ? EXIT_BUSY : EXIT_IO;
    }
    static char sum[262144];
    size_t so = 0;
    int n = provenance(sum, sizeof sum, argc, argv, &p, lce_out_run_id(out), start);
    if (n > 0) so = (size_t)n;
    put_params(&p, sum, sizeof sum, &so);
    status = write_cycle(cy, &r, out, sum, sizeof sum, &so);
    lce_fmt_put(sum, sizeof sum, &so, "analysis\tperiodic orbit by shooting (Newton-Krylov on the state and the "
                "period, N steps dt = T/N of the program's step; docs/cycle.md)\n");
    lce_fmt_put(sum, sizeof sum, &so, "cpu_s\t%.6g\n", cpu_seconds() - c0);
    lce_fmt_put(sum, sizeof sum, &so, "status\t%s\n", status ? "failed" : "complete");
    if (so >= sizeof sum) { msg("summary.tsv: text too long"); status = status ? status : EXIT_IO; }
    if (lce_out_finish(out, sum, status == 0, err, sizeof err) != LCE_OK) {
        msg("%s", err);
        if (!status) status = EXIT_IO;
    }
    if (!status)
        msg("%s: cycle %.9g Hz, tip amplitude %.6g m (mean %.3g m), largest multiplier %.6g: %s; "
            "output in %s", p.name, r.freq, r.tip_amp, r.tip_mean, r.mu_max,
            r.stable < 0 ? "stability undetermined (multipliers fail their check)" : r.stable ? "stable" : "unstable", dir);
    lce_out_close(out);
    lce_cycle_free(cy);
    return status;
}
