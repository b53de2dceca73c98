/* main_fit.c -- lcebeam fit SCENE --data FILE --fit KEY[,KEY...] [--set k=v]... [--out DIR]
 * [--jobs N] [--max-runs N] [--force]: calibrate scene keys against a measured history
 * (src/fit/fit.h, docs/fit.md).  Everything is checked before anything is written: bad
 * data, keys or options exit 2 with one located line and leave no folder.  The fit runs
 * in memory; then DIR gets fit.tsv, fit_corr.tsv, fit_history.tsv and summary.tsv, as a
 * run folder's files are written (locked, partial names, committed together). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fit.h"
#include "main_cli.h"
#include "output.h"
#include "split.h"

typedef struct {
    const char *data, *keys;
    int jobs, max_runs;
} fit_args;

static int parse_count(const char *opt, const char *arg, int lo, int hi, int *v)
{
    char *end = NULL;
    long x = arg ? strtol(arg, &end, 10) : -1;
    if (!arg || end == arg || *end || x < lo || x > hi) {
        msg("%s: expected a whole number in %d..%d, got '%s'", opt, lo, hi, arg ? arg : "");
        return -EXIT_INPUT;
    }
    *v = (int)x;
    return 2;
}

static int fit_opt(int argc, char **argv, int i, void *ctx)
{
    fit_args *a = ctx;
    const char *o = argv[i], *next = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(o, "--data") || !strcmp(o, "--fit")) {
        if (!next || !next[0]) { msg("%s: missing %s", o, o[2] == 'd' ? "file" : "KEY[,KEY...]"); return -EXIT_INPUT; }
        if (o[2] == 'd') a->data = next;
        else a->keys = next;
        return 2;
    }
    if (!strcmp(o, "--jobs")) return parse_count(o, next, 1, 64, &a->jobs);
    if (!strcmp(o, "--max-runs")) return parse_count(o, next, 1, 100000, &a->max_runs);
    return 0;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Text of a whole file into the folder under its partial name (committed by finish). */
static int put_file(lce_out *out, const char *name, const char *text)
{
    int fd = lce_out_tmp_open(out);
    if (fd < 0) return LCE_EIO;
    size_t n = strlen(text), done = 0;
    while (done < n) {
        ssize_t w = write(fd, text + done, n - done);
        if (w <= 0) { lce_out_tmp_discard(out, fd); return LCE_EIO; }
        done += (size_t)w;
    }
    if (fsync(fd) != 0) { lce_out_tmp_discard(out, fd); return LCE_EIO; }
    return lce_out_tmp_commit(out, fd, name);
}

static void put_g(char *buf, size_t len, size_t *o, double v)
{
    char b[32];
    if (isnan(v)) snprintf(b, sizeof b, "nan");
    else if (isinf(v)) snprintf(b, sizeof b, v > 0 ? "inf" : "-inf");
    else lce_fmt_g17(b, v);
    lce_fmt_put(buf, len, o, "%s", b);
}

static int write_tables(lce_out *out, const lce_fit_result *r, const lce_fit_data *d)
{
    static char text[1 << 16];
    const int K = r->nkey;
    const char *id = lce_out_run_id(out);
    size_t o = 0;
    lce_fmt_put(text, sizeof text, &o, "# key\tunit\tscale\tstart\tvalue\tstderr\tlo95\thi95\n# run_id\t%s\n", id);
    for (int k = 0; k < K; k++) {
        lce_key_info in;
        lce_params_key_info(r->key[k], &in);
        lce_fmt_put(text, sizeof text, &o, "%s\t%s\t%s", in.name, in.unit, r->logs[k] ? "log" : "linear");
        const double v[] = {r->start[k], r->value[k], r->se[k], r->lo95[k], r->hi95[k]};
        for (int j = 0; j < 5; j++) { lce_fmt_put(text, sizeof text, &o, "\t"); put_g(text, sizeof text, &o, v[j]); }
        lce_fmt_put(text, sizeof text, &o, "\n");
    }
    if (o >= sizeof text || put_file(out, "fit.tsv", text) != LCE_OK) return LCE_EIO;
    o = 0;
    lce_fmt_put(text, sizeof text, &o, "# key");
    for (int k = 0; k < K; k++) lce_fmt_put(text, sizeof text, &o, "\t%s", lce_params_key(r->key[k]));
    lce_fmt_put(text, sizeof text, &o, "\n# run_id\t%s\n", id);
    for (int a = 0; a < K; a++) {
        lce_fmt_put(text, sizeof text, &o, "%s", lce_params_key(r->key[a]));
        for (int b = 0; b < K; b++) { lce_fmt_put(text, sizeof text, &o, "\t"); put_g(text, sizeof text, &o, r->corr[a * K + b]); }
        lce_fmt_put(text, sizeof text, &o, "\n");
    }
    if (o >= sizeof text || put_file(out, "fit_corr.tsv", text) != LCE_OK) return LCE_EIO;
    /* fit_history.tsv: t, then per column data, model, residual (data - model), sigma */
    static char names[1 + 4 * LCE_FIT_MAXCOL][48];
    const char *cols[1 + 4 * LCE_FIT_MAXCOL];
    static const char *const SUF[] = {"", "_model", "_resid", "_sigma"};
    int nc = 0;
    cols[nc++] = "t";
    for (int c = 0; c < d->ncol; c++)
        for (int j = 0; j < 4; j++) {
            snprintf(names[nc], sizeof names[nc], "%s%s", lce_split_history_col(d->col[c]), SUF[j]);
            cols[nc] = names[nc];
            nc++;
        }
    lce_table tb = {0};
    if (lce_table_open(&tb, out, "fit_history", nc, cols) != LCE_OK) return LCE_EIO;
    for (int i = 0; i < d->nrow; i++) {
        double v[1 + 4 * LCE_FIT_MAXCOL];
        v[0] = d->t[i];
        for (int c = 0; c < d->ncol; c++) {
            size_t ic = (size_t)i * d->ncol + c;
            double y = d->y[ic], m = r->model[ic];
            v[1 + 4 * c] = y;
            v[2 + 4 * c] = m;
            v[3 + 4 * c] = y - m;
            v[4 + 4 * c] = d->has_sig[c] ? d->sig[ic] : r->sigma_col[c];
        }
        lce_table_row(&tb, v);
    }
    return lce_table_close(&tb);
}

static int summary_text(char *buf, size_t len, int argc, char **argv, const lce_fit_result *r, const lce_fit_data *d,
                        const char *id, time_t start, double wall)
{
    int n = provenance(buf, len, argc, argv, &r->best, id, start);
    if (n < 0 || (size_t)n >= len) return -1;
    size_t o = (size_t)n;
    const int K = r->nkey;
    /* as a run's summary: complete, and the last time the model ran to */
    lce_fmt_put(buf, len, &o, "status\tcomplete\nt_reached\t%.17g\n", d->t[d->nrow - 1]);
    lce_fmt_put(buf, len, &o, "fit_data\t%s\nfit_keys\t", d->path);
    for (int k = 0; k < K; k++) lce_fmt_put(buf, len, &o, "%s%s", k ? "," : "", lce_params_key(r->key[k]));
    lce_fmt_put(buf, len, &o, "\n");
    for (int k = 0; k < K; k++) {
        const char *nm = lce_params_key(r->key[k]);
        const struct { const char *suf; double v; } L[] = {
            {"", r->value[k]}, {"_stderr", r->se[k]}, {"_start", r->start[k]}, {"_lo95", r->lo95[k]}, {"_hi95", r->hi95[k]}};
        for (size_t j = 0; j < sizeof L / sizeof *L; j++) {
            lce_fmt_put(buf, len, &o, "fit_%s%s\t", nm, L[j].suf);
            put_g(buf, len, &o, L[j].v);
            lce_fmt_put(buf, len, &o, "\n");
        }
    }
    lce_fmt_put(buf, len, &o, "fit_chi2\t");
    put_g(buf, len, &o, r->chi2);
    lce_fmt_put(buf, len, &o, "\nfit_dof\t%d\nfit_nobs\t%d\nfit_runs\t%d\nfit_iters\t%d\nfit_status\t%s\n", r->dof, r->nobs,
                r->runs, r->iters, lce_fit_status_word(r->status));
    lce_fmt_put(buf, len, &o, "fit_noise\t%s\n", r->sigma_estimated ? "estimated from the residuals (reduced chi2 = 1)"
                                                                     : "given (sigma_ columns)");
    for (int c = 0; c < d->ncol; c++)
        if (!d->has_sig[c]) {
            lce_fmt_put(buf, len, &o, "fit_sigma_%s\t", lce_split_history_col(d->col[c]));
            put_g(buf, len, &o, r->sigma_col[c]);
            lce_fmt_put(buf, len, &o, "\n");
        }
    lce_fmt_put(buf, len, &o, "fit_t95\t%.6g\nfit_singular_values\t", r->tq);
    for (int k = 0; k < K; k++) lce_fmt_put(buf, len, &o, "%s%.6g", k ? " " : "", r->sv[k]);
    lce_fmt_put(buf, len, &o, "\nfit_sv_floor\t%.6g\nfit_h\t%g %g\nwall_s\t%.3f\n", r->sv_floor, r->h_iter, r->h_final, wall);
    lce_fmt_put(buf, len, &o, "warnings\t");
    for (int i = 0; i < r->warn.n; i++) lce_fmt_put(buf, len, &o, "%s%s", i ? " | " : "", r->warn.msg[i]);
    lce_fmt_put(buf, len, &o, "%s\n", r->warn.n ? "" : "none");
    /* the scene at the answer (its discretization as the fit held it) */
    for (int k = 0; k < lce_params_nkeys(); k++) {
        char v[64];
        lce_params_format(&r->best, k, v, sizeof v);
        lce_fmt_put(buf, len, &o, "%s\t%s\n", lce_params_key(k), v);
    }
    return o < len ? (int)o : -1;
}

static void print_result(const lce_fit_result *r, const lce_fit_data *d, double wall)
{
    printf("%-14s %-10s %14s %14s %12s  %s\n", "key", "unit", "start", "value", "stderr", "95 % interval");
    for (int k = 0; k < r->nkey; k++) {
        lce_key_info in;
        lce_params_key_info(r->key[k], &in);
        printf("%-14s %-10s %14.6g %14.6g %12.3g  [%.6g, %.6g]\n", in.name, in.unit, r->start[k], r->value[k], r->se[k],
               r->lo95[k], r->hi95[k]);
    }
    printf("chi2 %.6g, dof %d (%d values), %s; %d runs, %d iterations, %.2f s; status %s\n", r->chi2, r->dof, r->nobs,
           r->sigma_estimated ? "noise estimated from the residuals (reduced chi2 = 1 by construction)"
                              : "noise from the sigma_ columns",
           r->runs, r->iters, wall, lce_fit_status_word(r->status));
    for (int c = 0; c < d->ncol; c++)
        if (!d->has_sig[c]) printf("  sigma of %s estimated: %.4g\n", lce_split_history_col(d->col[c]), r->sigma_col[c]);
    fflush(stdout);
}

int cmd_fit(int argc, char **argv)
{
    if (argc < 3 || argv[2][0] == '-') {
        msg("fit needs a scene file (try --help)");
        return EXIT_INPUT;
    }
    static lce_params p, base;
    static lce_fit_data d;
    static lce_fit_result r;
    run_opts o;
    fit_args a = {NULL, NULL, 1, 0};
    char err[1024];
    int st = load_scene(argc, argv, 2, &p, &base, &o, fit_opt, &a);
    if (st) return st;
    if (!a.data) { msg("fit: --data FILE is required"); return EXIT_INPUT; }
    if (!a.keys) { msg("fit: --fit KEY[,KEY...] is required"); return EXIT_INPUT; }
    int key[LCE_FIT_MAXKEY], nkey = 0;
    if (lce_fit_keys(&p, a.keys, key, &nkey, err, sizeof err) != LCE_OK) { msg("%s", err); return EXIT_INPUT; }
    int rc = lce_fit_data_read(&d, a.data, &p, err, sizeof err);
    if (rc != LCE_OK) { msg("%s", err); return rc == LCE_ENOMEM ? EXIT_IO : EXIT_INPUT; }   /* unreadable: bad input too */
    if (d.nobs <= nkey) {
        msg("%s: %d values cannot determine %d keys", a.data, d.nobs, nkey);
        lce_fit_data_free(&d);
        return EXIT_INPUT;
    }
    char dir[4096];
    if (o.out) snprintf(dir, sizeof dir, "%s", o.out);
    else {
        char b[4000];
        default_dir(&p, &base, b, sizeof b);
        snprintf(dir, sizeof dir, "%s-fit", b);
    }
    time_t start = time(NULL);
    double t0 = now_s();
    lce_fit_opts fo = {a.jobs, a.max_runs, NULL};
    err[0] = '\0';
    rc = lce_fit_run(&p, &d, key, nkey, &fo, &r, err, sizeof err);
    double wall = now_s() - t0;
    if (rc != LCE_OK) {
        msg("%s: %s", argv[2], err);
        lce_fit_data_free(&d);
        return rc == LCE_ENOMEM ? EXIT_IO : rc == LCE_EPARSE ? EXIT_INPUT : EXIT_SOLVER;
    }
    for (int i = 0; i < r.warn.n; i++) msg("warning: %s", r.warn.msg[i]);
    print_result(&r, &d, wall);
    lce_out *out = NULL;
    lce_out_opts oo = {o.force, NULL, NULL};
    rc = lce_out_open(&out, dir, &oo, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s", err);
        lce_fit_result_free(&r);
        lce_fit_data_free(&d);
        return rc == LCE_EBUSY ? EXIT_BUSY : EXIT_IO;
    }
    static char summary[1 << 17];
    int ok = write_tables(out, &r, &d) == LCE_OK &&
             summary_text(summary, sizeof summary, argc, argv, &r, &d, lce_out_run_id(out), start, wall) > 0 &&
             lce_out_finish(out, summary, 1, err, sizeof err) == LCE_OK;
    if (!ok) msg("%s", lce_out_error(out) ? lce_out_error(out) : err[0] ? err : "cannot write the fit's files");
    lce_out_close(out);
    lce_fit_result_free(&r);
    lce_fit_data_free(&d);
    if (!ok) return EXIT_IO;
    msg("%s: %d keys fitted to %s in %d runs (%.2f s), status %s; output in %s", p.name, nkey, a.data, r.runs, wall,
        lce_fit_status_word(r.status), dir);
    return 0;
}
