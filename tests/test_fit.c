/* test_fit.c -- calibration (src/fit/, lcebeam fit; docs/fit.md).
 *
 * Synthetic data are made with the program itself (lce_split_run_at at the true values)
 * plus Gaussian noise from a fixed-seed generator, on a fast variant of bend (t_end =
 * 3 s, no shapes).  Checks:
 *   - the run lands on the data's own times: rows at off-grid times carry exactly those
 *     times, and agree with a run whose output grid holds them, to within tol;
 *   - coverage: COVER_DRAWS noise draws (sigma estimated from the residuals, Student's t):
 *     each key's true value inside its 95 % interval in 95 % +- 3 binomial sd of the
 *     draws; the spread of the estimates equals the mean stated error (+-15 %); the mean
 *     of the estimated sigma^2 equals the true one (+-4 sd: the dof correction);
 *   - Student's t quantiles against the tables;
 *   - zeta/C_th degenerate on tip-only data (warning naming zeta*C_th and T_max) and
 *     determined with T_max;
 *   - a start a factor 3 off in each of three keys converges to the same answer (within
 *     0.1 standard error), within a few dozen runs; --jobs 2 gives the same bits;
 *   - bad data and bad keys refused with a located message; through the binary: exit 2,
 *     one line, no folder; a good fit writes its four files.
 */
#include <check.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fit.h"
#include "lce_alloc.h"
#include "split.h"
#include "util_check.h"
#include "util_scene.h"

#define COVER_DRAWS 400

/* ---- noise: xorshift64* and Box-Muller, fixed seed ---------------------------------- */

static uint64_t rng_state;
static double uniform(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return ((rng_state * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}
static double gauss(void)
{
    double u = uniform(), v = uniform();
    return sqrt(-2.0 * log(u > 0 ? u : 1e-300)) * cos(6.283185307179586 * v);
}

/* ---- the fast variant and its true histories --------------------------------------- */

static void fast_bend(lce_params *p, const char *effects)
{
    load(p, "bend");
    set(p, "t_end=3");
    set(p, "dt_shape=0");
    char kv[64];
    snprintf(kv, sizeof kv, "effects=%s", effects);
    set(p, kv);
}

static int hist_col(const char *name)
{
    for (int i = 0; i < lce_split_history_ncol(); i++)
        if (!strcmp(lce_split_history_col(i), name)) return i;
    ck_abort_msg("no history column %s", name);
    return -1;
}

typedef struct {
    double *rows;
} rows_ctx;
static void keep_row(void *ctx, int i, const double *row)
{
    rows_ctx *c = ctx;
    memcpy(c->rows + (size_t)i * lce_split_history_ncol(), row, (size_t)lce_split_history_ncol() * sizeof *row);
}

/* The model's rows at times[0..n) (all history columns) into rows. */
static void truth(const lce_params *p, const double *times, int n, double *rows)
{
    int rc;
    lce_split *s = lce_split_alloc(p, &rc);
    ck_assert_msg(s, "alloc: %s", lce_strerror(rc));
    rows_ctx c = {rows};
    rc = lce_split_run_at(s, times, n, keep_row, &c, NULL);
    ck_assert_msg(rc == LCE_OK, "run_at: %s", lce_strerror(rc));
    lce_split_free(s);
}

/* A data table: columns cols[0..nc) of rows plus noise sd[c] (sigma_ columns when
 * with_sigma), as text. */
static char *table_text(const double *times, int n, const double *rows, const char *const *cols, int nc,
                        const double *sd, int with_sigma)
{
    size_t len = 64 + (size_t)n * (size_t)(nc + 1) * 60;
    char *b = malloc(len);
    size_t o = (size_t)snprintf(b, len, "# t");
    for (int c = 0; c < nc; c++) o += (size_t)snprintf(b + o, len - o, "\t%s", cols[c]);
    for (int c = 0; c < nc && with_sigma; c++) o += (size_t)snprintf(b + o, len - o, "\tsigma_%s", cols[c]);
    o += (size_t)snprintf(b + o, len - o, "\n");
    for (int i = 0; i < n; i++) {
        o += (size_t)snprintf(b + o, len - o, "%.17g", times[i]);
        for (int c = 0; c < nc; c++)
            o += (size_t)snprintf(b + o, len - o, "\t%.17g", rows[(size_t)i * HIST_NCOL + hist_col(cols[c])] + sd[c] * gauss());
        for (int c = 0; c < nc && with_sigma; c++) o += (size_t)snprintf(b + o, len - o, "\t%.17g", sd[c]);
        o += (size_t)snprintf(b + o, len - o, "\n");
    }
    return b;
}

static int fit_text(const lce_params *p, const char *text, const char *keys, int jobs, lce_fit_result *r)
{
    lce_fit_data d;
    char err[1024];
    int key[LCE_FIT_MAXKEY], nkey;
    ck_assert_msg(lce_fit_data_parse(&d, "syn.tsv", text, strlen(text), p, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_fit_keys(p, keys, key, &nkey, err, sizeof err) == LCE_OK, "%s", err);
    lce_fit_opts o = {jobs, 0, NULL};
    int rc = lce_fit_run(p, &d, key, nkey, &o, r, err, sizeof err);
    ck_assert_msg(rc == LCE_OK, "fit: %s", err);
    lce_fit_data_free(&d);
    return rc;
}

static void times_every(double dt, int n, double *t)
{
    for (int i = 0; i < n; i++) t[i] = dt * (i + 1);
}

/* ---- landing on the data's times ------------------------------------------------------ */

START_TEST(run_lands_on_the_data_times)
{
    lce_params p, q;
    fast_bend(&p, "both");
    const double t[] = {0.0, 0.123, 0.5, 1.777, 2.0001, 3.0};
    const int n = 6;
    double a[6 * HIST_NCOL], b[6 * HIST_NCOL];
    truth(&p, t, n, a);
    for (int i = 0; i < n; i++) ck_assert_msg(a[i * HIST_NCOL] == t[i], "row %d at t = %.17g, asked %.17g", i, a[i * HIST_NCOL], t[i]);
    /* the same times on a run's own output grid (dt_out = 1e-4 s holds them all) */
    q = p;
    set(&q, "dt_out=0.0001");
    truth(&q, t, n, b);
    const int iy = hist_col("tip_y"), iT = hist_col("T_max");
    for (int i = 0; i < n; i++) {
        ck_assert_msg(fabs(a[i * HIST_NCOL + iy] - b[i * HIST_NCOL + iy]) <= p.tol * p.L,
                      "t = %g: tip_y %.9g against %.9g on the grid (tol L = %g)", t[i], a[i * HIST_NCOL + iy],
                      b[i * HIST_NCOL + iy], p.tol * p.L);
        ck_assert(fabs(a[i * HIST_NCOL + iT] - b[i * HIST_NCOL + iT]) <= 1e-3 * (b[i * HIST_NCOL + iT] - p.T_0) + 1e-9);
    }
    /* refused: not increasing, beyond t_end */
    int rc;
    lce_split *s = lce_split_alloc(&p, &rc);
    rows_ctx c = {a};
    const double bad[] = {0.5, 0.4};
    ck_assert_int_eq(lce_split_run_at(s, bad, 2, keep_row, &c, NULL), LCE_EARG);
    const double late[] = {3.5};
    ck_assert_int_eq(lce_split_run_at(s, late, 1, keep_row, &c, NULL), LCE_EARG);
    lce_split_free(s);
}
END_TEST

/* ---- coverage ------------------------------------------------------------------------ */

START_TEST(t_quantiles_match_the_tables)
{
    const struct { int dof; double q; } T[] = {{1, 12.7062}, {2, 4.30265}, {5, 2.57058}, {10, 2.22814},
                                              {30, 2.04227}, {100, 1.98397}};
    for (size_t i = 0; i < sizeof T / sizeof *T; i++)
        ck_assert_msg(fabs(lce_fit_t95(T[i].dof) - T[i].q) < 2e-5 * T[i].q, "t95(%d) = %.6g, table %.6g", T[i].dof,
                      lce_fit_t95(T[i].dof), T[i].q);
    ck_assert(fabs(lce_fit_t95(0) - 1.959964) < 1e-6);
}
END_TEST

START_TEST(intervals_cover_the_truth)
{
    lce_params p;
    fast_bend(&p, "chemical");
    enum { N = 10 };
    double t[N], rows[N * HIST_NCOL];
    times_every(0.3, N, t);
    truth(&p, t, N, rows);
    const char *cols[] = {"tip_y"};
    const double sd[] = {2e-6};
    const double true_v[] = {p.Gamma, p.C_ch};
    int inside[2] = {0, 0}, runs_max = 0;
    double sum[2] = {0}, sum2[2] = {0}, se_sum[2] = {0}, s2_sum = 0.0;
    rng_state = 0x9E3779B97F4A7C15ULL;
    for (int k = 0; k < COVER_DRAWS; k++) {
        char *text = table_text(t, N, rows, cols, 1, sd, 0);
        lce_fit_result r;
        fit_text(&p, text, "Gamma,C_ch", 1, &r);
        free(text);
        ck_assert_msg(r.status == LCE_FIT_CONVERGED, "draw %d: status %s", k, lce_fit_status_word(r.status));
        ck_assert(r.sigma_estimated && r.dof == N - 2);
        /* log keys: the interval is exp(ln v +- t95(dof) se/v), Student's t as the noise is estimated */
        for (int j = 0; j < 2; j++)
            ck_assert_msg(fabs(0.5 * log(r.hi95[j] / r.lo95[j]) - lce_fit_t95(N - 2) * r.se[j] / r.value[j]) <=
                              1e-9 * lce_fit_t95(N - 2) * r.se[j] / r.value[j],
                          "draw %d key %d: interval [%g, %g] against t95 %g se %g", k, j, r.lo95[j], r.hi95[j],
                          lce_fit_t95(N - 2), r.se[j]);
        for (int j = 0; j < 2; j++) {
            inside[j] += r.lo95[j] <= true_v[j] && true_v[j] <= r.hi95[j];
            sum[j] += r.value[j];
            sum2[j] += r.value[j] * r.value[j];
            se_sum[j] += r.se[j];
        }
        s2_sum += r.sigma_col[0] * r.sigma_col[0] / (sd[0] * sd[0]);
        if (r.runs > runs_max) runs_max = r.runs;
        lce_fit_result_free(&r);
    }
    const double n = COVER_DRAWS, expect = 0.95 * n, tol = 3.0 * sqrt(n * 0.95 * 0.05);
    for (int j = 0; j < 2; j++) {
        double mean = sum[j] / n, sdv = sqrt(fmax(sum2[j] / n - mean * mean, 0.0) * n / (n - 1));
        double ratio = se_sum[j] / n / sdv;
        fprintf(stderr, "coverage %s: %d of %d inside the 95 %% interval (expected %.0f +- %.1f); "
                        "mean error / spread of the estimates %.3f; at most %d runs a fit\n",
                j ? "C_ch" : "Gamma", inside[j], COVER_DRAWS, expect, tol, ratio, runs_max);
        ck_assert_msg(fabs(inside[j] - expect) <= tol, "key %d: %d of %d inside", j, inside[j], COVER_DRAWS);
        ck_assert_msg(fabs(ratio - 1.0) <= 0.15, "key %d: stated error / spread %.3f", j, ratio);
    }
    /* E[s^2] = sigma^2 with the dof correction; one draw's s^2/sigma^2 has sd sqrt(2/dof) */
    double m = s2_sum / n, band = 4.0 * sqrt(2.0 / (N - 2)) / sqrt(n);
    fprintf(stderr, "mean estimated sigma^2 / true: %.3f (+- %.3f)\n", m, band);
    ck_assert_msg(fabs(m - 1.0) <= band, "mean s^2/sigma^2 = %.3f, band %.3f", m, band);
}
END_TEST

/* ---- identifiability ---------------------------------------------------------------------- */

START_TEST(zeta_and_c_th_degenerate_on_tip_data_alone)
{
    lce_params p;
    fast_bend(&p, "both");
    enum { N = 15 };
    double t[N], rows[N * HIST_NCOL];
    times_every(0.2, N, t);
    truth(&p, t, N, rows);
    rng_state = 12345;
    const char *cols[] = {"tip_y", "T_max"};
    const double sd[] = {2e-7, 0.02};
    char *text = table_text(t, N, rows, cols, 1, sd, 1);
    lce_fit_result r;
    fit_text(&p, text, "zeta,C_th", 1, &r);
    free(text);
    ck_assert_msg(r.status == LCE_FIT_DEGENERATE, "status %s", lce_fit_status_word(r.status));
    ck_assert(isinf(r.se[0]) && isinf(r.se[1]));
    ck_assert(r.undetermined[1] && !r.undetermined[0]);
    int named = 0;
    for (int i = 0; i < r.warn.n; i++) {
        fprintf(stderr, "tip only: %s\n", r.warn.msg[i]);
        named |= strstr(r.warn.msg[i], "zeta and C_th") && strstr(r.warn.msg[i], "only zeta*C_th is") &&
                 strstr(r.warn.msg[i], "T_max");
    }
    ck_assert_msg(named, "no warning naming zeta and C_th, the product and T_max");
    lce_fit_result_free(&r);
    /* with T_max both are determined, and the truth is inside the intervals */
    text = table_text(t, N, rows, cols, 2, sd, 1);
    fit_text(&p, text, "zeta,C_th", 1, &r);
    free(text);
    ck_assert_msg(r.status == LCE_FIT_CONVERGED, "status %s", lce_fit_status_word(r.status));
    for (int i = 0; i < r.warn.n; i++) fprintf(stderr, "with T_max: %s\n", r.warn.msg[i]);
    const double tv[] = {p.zeta, p.C_th};
    for (int j = 0; j < 2; j++) {
        ck_assert(isfinite(r.se[j]) && r.se[j] > 0);
        ck_assert_msg(fabs(r.value[j] - tv[j]) < 4.0 * r.se[j], "key %d: %g +- %g, true %g", j, r.value[j], r.se[j], tv[j]);
    }
    ck_assert(r.sv[1] > 100.0 * r.sv_floor);
    lce_fit_result_free(&r);
}
END_TEST

/* ---- far start, threads -------------------------------------------------------------------- */

START_TEST(far_start_converges_to_the_same_answer)
{
    lce_params p, q;
    fast_bend(&p, "both");
    enum { N = 15 };
    double t[N], rows[N * HIST_NCOL];
    times_every(0.2, N, t);
    truth(&p, t, N, rows);
    rng_state = 777;
    const char *cols[] = {"tip_y", "T_max"};
    const double sd[] = {2e-7, 0.02};
    char *text = table_text(t, N, rows, cols, 2, sd, 1);
    lce_fit_result a, b, c;
    fit_text(&p, text, "zeta,C_th,C_ch", 1, &a);
    fit_text(&p, text, "zeta,C_th,C_ch", 2, &c);
    q = p;
    set(&q, "zeta=375000");
    set(&q, "C_th=1e-4");
    set(&q, "C_ch=0.024");
    fit_text(&q, text, "zeta,C_th,C_ch", 2, &b);
    free(text);
    ck_assert_msg(a.status == LCE_FIT_CONVERGED && b.status == LCE_FIT_CONVERGED, "status %s, %s",
                  lce_fit_status_word(a.status), lce_fit_status_word(b.status));
    fprintf(stderr, "far start: %d runs (%d iterations); from the truth %d runs\n", b.runs, b.iters, a.runs);
    /* a start a factor 3 off may need another discretization than the answer (bend: n_s
     * 37 there for the larger turning, 6 at the answer), and the fit then converges again
     * on the answer's (the answer does not depend on the start): that pass costs about
     * what a fit from the truth costs */
    ck_assert_msg(b.runs <= 60 + a.runs, "%d runs from the far start (%d from the truth)", b.runs, a.runs);
    for (int j = 0; j < 3; j++) {
        ck_assert_msg(fabs(a.value[j] - b.value[j]) < 0.1 * a.se[j], "key %d: %.9g against %.9g (se %g)", j, a.value[j],
                      b.value[j], a.se[j]);
        ck_assert(memcmp(&a.value[j], &c.value[j], sizeof(double)) == 0);   /* --jobs 2: the same bits */
        ck_assert(memcmp(&a.se[j], &c.se[j], sizeof(double)) == 0);
    }
    lce_fit_result_free(&a);
    lce_fit_result_free(&b);
    lce_fit_result_free(&c);
}
END_TEST

/* ---- refusals ---------------------------------------------------------------------------- */

static void refused(const lce_params *p, const char *text, const char *want)
{
    lce_fit_data d;
    char err[1024] = "";
    int rc = lce_fit_data_parse(&d, "x.tsv", text, strlen(text), p, err, sizeof err);
    ck_assert_msg(rc == LCE_EPARSE, "accepted: %s", text);
    ck_assert_msg(strstr(err, want), "message '%s' lacks '%s'", err, want);
    ck_assert(d.t == NULL && d.y == NULL);
}

START_TEST(bad_data_refused_with_a_located_message)
{
    lce_params p, c;
    fast_bend(&p, "both");
    fast_bend(&c, "chemical");
    refused(&p, "# t\ttip_q\n1\t2\n", "x.tsv:1: column 'tip_q': not a history.tsv column");
    refused(&p, "# t\ttip_y\n1\t2e-3\n3.5\t2e-3\n", "x.tsv:3: column 't': 3.5 s is beyond the scene's t_end = 3 s");
    refused(&p, "# t\ttip_y\n1\t2e-3\n# c\n0.5\t2e-3\n", "x.tsv:4: column 't': 0.5 s does not increase");
    refused(&p, "# t\ttip_y\n1\t2e-3\n1\t2e-3\n", "x.tsv:3: column 't'");
    refused(&p, "# t\ttip_y\tT_max\n1\t2e-3\n", "x.tsv:2: 2 values in the row, the header has 3 columns");
    refused(&p, "# t\ttip_y\n1\tabc\n", "x.tsv:2: column 'tip_y': 'abc' is not a number");
    refused(&p, "# t\ttip_y\n1\tinf\n", "x.tsv:2: column 'tip_y': 'inf' is not a number");
    refused(&p, "", "x.tsv:1: no header");
    refused(&p, "# t\ttip_y\n", "x.tsv: no rows of data");
    refused(&p, "# t\ttip_y\n1\tnan\n", "x.tsv: every value is nan");
    refused(&p, "1\t2\n", "x.tsv:1: the first line must be the header");
    refused(&p, "# t\tdt\n1\t2\n", "x.tsv:1: column 'dt': a solver statistic");
    refused(&p, "# t\ttip_y\tsigma_tip_y\n1\t2e-3\t0\n", "x.tsv:2: column 'sigma_tip_y': 0 is not a standard deviation");
    refused(&p, "# t\ttip_y\tsigma_stress\n1\t2e-3\t1\n", "x.tsv:1: column 'sigma_stress': no data column");
    refused(&c, "# t\tT_max\n1\t300\n", "x.tsv:1: column 'T_max': the scene's model has no temperature");
    /* accepted: nan for a missing value, comments, spaces */
    lce_fit_data d;
    char err[512];
    const char *ok = "# t tip_y T_max sigma_T_max\n# run_id x\n0.5 1e-3 nan nan\n1 2e-3 300 0.1\n";
    ck_assert_msg(lce_fit_data_parse(&d, "x.tsv", ok, strlen(ok), &p, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(d.nrow, 2);
    ck_assert_int_eq(d.nobs, 3);
    ck_assert(d.has_sig[1] && !d.has_sig[0]);
    lce_fit_data_free(&d);
}
END_TEST

static void key_refused(const lce_params *p, const char *keys, const char *want)
{
    int key[LCE_FIT_MAXKEY], n;
    char err[512] = "";
    ck_assert_int_eq(lce_fit_keys(p, keys, key, &n, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, want), "message '%s' lacks '%s'", err, want);
}

START_TEST(bad_keys_refused)
{
    lce_params p, c;
    fast_bend(&p, "both");
    fast_bend(&c, "chemical");
    key_refused(&p, "bc", "--fit: key 'bc': not a number key");
    key_refused(&p, "n_s", "--fit: key 'n_s': not a number key");
    key_refused(&p, "t_end", "--fit: key 't_end': a run or discretization setting");
    key_refused(&p, "zetta", "--fit: key 'zetta': no such key (did you mean 'zeta'?)");
    key_refused(&p, "zeta,zeta", "--fit: key 'zeta': given twice");
    key_refused(&c, "C_ch,C_th", "--fit: key 'C_th': the scene's model has no heat (effects = chemical)");
    key_refused(&p, "eta", "--fit: key 'eta': acts only with inertia = on");
    int key[LCE_FIT_MAXKEY], n;
    char err[256];
    ck_assert_int_eq(lce_fit_keys(&p, "zeta,C_th,C_ch", key, &n, err, sizeof err), LCE_OK);
    ck_assert_int_eq(n, 3);
}
END_TEST

/* ---- through the binary ------------------------------------------------------------------ */

static char bin[PATH_MAX], root[PATH_MAX], tmp[PATH_MAX];

static int run_bin(const char *const *args, char **err_text)
{
    char po[PATH_MAX + 16], pe[PATH_MAX + 16];
    snprintf(po, sizeof po, "%s/out", tmp);
    snprintf(pe, sizeof pe, "%s/err", tmp);
    int st = bin_wait(bin_spawn(bin, root, args, po, pe));
    size_t n;
    *err_text = read_all(pe, &n);
    return st;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    ck_assert(f);
    fputs(text, f);
    fclose(f);
}

START_TEST(cli_refuses_bad_data_and_writes_a_good_fit)
{
    bin_setup(bin, root, tmp, "fit");
    char data[PATH_MAX + 16], out[PATH_MAX + 16];
    snprintf(data, sizeof data, "%s/d.tsv", tmp);
    snprintf(out, sizeof out, "%s/o", tmp);
    write_file(data, "# t\ttip_y\n0.5\t1e-3\nabc\t2e-3\n");
    const char *a1[] = {"fit", "data/bend.scene", "--set", "t_end=3", "--data", data, "--fit", "C_ch", "--out", out, NULL};
    char *e;
    ck_assert_int_eq(run_bin(a1, &e), 2);
    ck_assert_msg(strstr(e, "d.tsv:3: column 't': 'abc' is not a number") && strchr(e, '\n') == e + strlen(e) - 1, "%s", e);
    free(e);
    struct stat sb;
    ck_assert_msg(stat(out, &sb) != 0, "a folder was made for bad data");
    const char *a2[] = {"fit", "data/bend.scene", "--set", "effects=chemical", "--data", data, "--fit", "C_th", "--out", out, NULL};
    ck_assert_int_eq(run_bin(a2, &e), 2);
    ck_assert_msg(strstr(e, "--fit: key 'C_th'"), "%s", e);
    free(e);
    ck_assert(stat(out, &sb) != 0);
    /* a good one: the scene's own history as data */
    lce_params p;
    fast_bend(&p, "both");
    double t[10], rows[10 * HIST_NCOL];
    times_every(0.3, 10, t);
    truth(&p, t, 10, rows);
    const char *cols[] = {"tip_y"};
    const double sd[] = {1e-6};
    rng_state = 99;
    char *text = table_text(t, 10, rows, cols, 1, sd, 0);
    write_file(data, text);
    free(text);
    const char *a3[] = {"fit", "data/bend.scene", "--set", "t_end=3", "--set", "dt_shape=0", "--data", data,
                        "--fit", "C_ch", "--out", out, "--jobs", "2", NULL};
    ck_assert_int_eq(run_bin(a3, &e), 0);
    free(e);
    const char *files[] = {"fit.tsv", "fit_corr.tsv", "fit_history.tsv", "summary.tsv"};
    for (int i = 0; i < 4; i++) ck_assert_msg(exists(out, files[i]), "%s missing", files[i]);
    char sp[PATH_MAX + 32];
    snprintf(sp, sizeof sp, "%s/summary.tsv", out);
    size_t n;
    char *s = read_all(sp, &n);
    ck_assert(strstr(s, "\nfit_C_ch\t") && strstr(s, "\nfit_C_ch_stderr\t") && strstr(s, "\nfit_chi2\t") &&
              strstr(s, "\nfit_dof\t9\n") && strstr(s, "\nfit_runs\t") && strstr(s, "\nfit_status\tconverged\n") &&
              strstr(s, "fit_noise\testimated from the residuals"));
    free(s);
    table_t h;
    read_table(out, "fit_history", &h);
    ck_assert_int_eq(h.n, 10);
    int ci = table_col(&h, "tip_y"), cm = table_col(&h, "tip_y_model"), cr = table_col(&h, "tip_y_resid");
    for (int i = 0; i < h.n; i++) ck_assert(fabs(h.v[i][ci] - h.v[i][cm] - h.v[i][cr]) <= 1e-18);
    bin_teardown(tmp);
}
END_TEST

/* Every allocation of the fit failing in turn (its own and its runs' first ones): a clean
 * LCE_ENOMEM, nothing leaked. */
START_TEST(allocation_failures_unwind)
{
    lce_params p;
    fast_bend(&p, "chemical");
    double t[5], rows[5 * HIST_NCOL];
    times_every(0.5, 5, t);
    truth(&p, t, 5, rows);
    const char *cols[] = {"tip_y"};
    const double sd[] = {1e-6};
    rng_state = 5;
    char *text = table_text(t, 5, rows, cols, 1, sd, 1);
    lce_fit_data d;
    char err[512];
    int key[LCE_FIT_MAXKEY], nkey;
    ck_assert(lce_fit_keys(&p, "C_ch", key, &nkey, err, sizeof err) == LCE_OK);
    const long live0 = lce_alloc_live();
    int failed = 0;
    for (long k = 1; k <= 400; k++) {
        lce_alloc_fail_at(k);
        int rc = lce_fit_data_parse(&d, "a.tsv", text, strlen(text), &p, err, sizeof err);
        if (rc == LCE_OK) {
            lce_fit_result r;
            lce_fit_opts o = {1, 0, NULL};
            rc = lce_fit_run(&p, &d, key, nkey, &o, &r, err, sizeof err);
            if (rc == LCE_OK) lce_fit_result_free(&r);
            lce_fit_data_free(&d);
        }
        ck_assert_msg(rc == LCE_OK || rc == LCE_ENOMEM, "k = %ld: %s", k, lce_strerror(rc));
        failed += rc == LCE_ENOMEM;
        ck_assert_msg(lce_alloc_live() == live0, "k = %ld: %ld blocks leaked", k, lce_alloc_live() - live0);
    }
    lce_alloc_fail_at(0);
    ck_assert(failed > 100);
    free(text);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("fit");
    TCase *tc = tcase_create("land");
    tcase_add_test(tc, run_lands_on_the_data_times);
    suite_add_tcase(s, tc);
    tc = tcase_create("coverage");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, t_quantiles_match_the_tables);
    tcase_add_test(tc, intervals_cover_the_truth);
    suite_add_tcase(s, tc);
    tc = tcase_create("identify");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, zeta_and_c_th_degenerate_on_tip_data_alone);
    tcase_add_test(tc, far_start_converges_to_the_same_answer);
    suite_add_tcase(s, tc);
    tc = tcase_create("refuse");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, bad_data_refused_with_a_located_message);
    tcase_add_test(tc, bad_keys_refused);
    tcase_add_test(tc, cli_refuses_bad_data_and_writes_a_good_fit);
    tcase_add_test(tc, allocation_failures_unwind);
    suite_add_tcase(s, tc);
    return s;
}

int main(void) { return check_run(suite()); }
