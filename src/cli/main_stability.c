/* main_stability.c -- `lcebeam stability` (part of main: it prints and returns exit
 * statuses; the work is in the stability module, stability.h).
 *
 *   lcebeam stability SCENE [--set key=value]... [--find KEY=LO:HI] [--find-all]
 *                   [--points N] [--out DIR] [--force]
 *
 * The discretization from tol (lce_stab_choose: n_z as a run, a uniform mesh, n_s from
 * the critical value's error model); every critical value and frequency with its error,
 * Richardson from a second solve on n_s/2, printed with the digits the error supports.
 * DIR (default out/NAME-stability, or out/NAME-HASH-stability when --set changes the
 * scene) is a run folder like a run's (output.h: locked, committed whole); a folder that
 * holds an earlier stability analysis is replaced without --force (the analysis is
 * cheap and repeatable; the old files stay until the new ones are complete), one that
 * holds anything else (a run) only with --force:
 *   stability.tsv  without --find: every eigenvalue of the linearized system (pairs
 *                  once), largest growth rate first; with --find: the path, one row per
 *                  value of KEY analysed, its leading eigenvalue;
 *   summary.tsv    provenance, every parameter, the steady state and how it was found,
 *                  the leading eigenvalue; with --find: critical_KEY, critical_freq_Hz
 *                  and their _err (and _2, _3, ... for further crossings with
 *                  --find-all), the points that could not be analysed.
 * Exit status: 0 done, 1 output not written, 2 bad input or the analysis does not apply
 * (no steady lit equilibrium: decay = off, pulsed light, quasi-static; grazing light at
 * the equilibrium; --find: no point of the range analysable), 3 no steady state found,
 * 75 DIR in use by another run.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "lce_error.h"
#include "main_cli.h"
#include "output.h"
#include "stability.h"

typedef struct {
    int find, all, points;
    char key[64];
    double lo, hi;
} stab_opts;

/* --find KEY=LO:HI, --find-all, --points N */
static int stab_option(int argc, char **argv, int i, void *ctx)
{
    stab_opts *o = ctx;
    if (!strcmp(argv[i], "--find-all")) {
        o->all = 1;
        return 1;
    }
    if (!strcmp(argv[i], "--find") || !strcmp(argv[i], "--points")) {
        if (i + 1 >= argc) { msg("%s: missing value", argv[i]); return -EXIT_INPUT; }
        const char *v = argv[i + 1];
        char *end;
        if (!strcmp(argv[i], "--points")) {
            long n = strtol(v, &end, 10);
            if (*end || n < 3 || n > 128) { msg("--points: '%s' is not a count in 3..128", v); return -EXIT_INPUT; }
            o->points = (int)n;
            return 2;
        }
        const char *eq = strchr(v, '='), *colon = eq ? strchr(eq, ':') : NULL;
        if (!eq || !colon || eq == v || (size_t)(eq - v) >= sizeof o->key) {
            msg("--find: '%s' is not KEY=LO:HI", v);
            return -EXIT_INPUT;
        }
        memcpy(o->key, v, (size_t)(eq - v));
        o->key[eq - v] = '\0';
        o->lo = strtod(eq + 1, &end);
        if (end != colon) { msg("--find: '%s': LO is not a number", v); return -EXIT_INPUT; }
        o->hi = strtod(colon + 1, &end);
        if (*end || colon[1] == '\0') { msg("--find: '%s': HI is not a number", v); return -EXIT_INPUT; }
        if (!(o->lo < o->hi) || !isfinite(o->lo) || !isfinite(o->hi)) {
            msg("--find: '%s': needs LO < HI", v);
            return -EXIT_INPUT;
        }
        o->find = 1;
        return 2;
    }
    return 0;
}

static double cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
           1e-6 * ru.ru_stime.tv_usec;
}

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *steady_name(int m)
{
    return m == LCE_STEADY_NEWTON ? "newton" : m == LCE_STEADY_CONTINUATION ? "newton with continuation in J"
         : m == LCE_STEADY_MARCH ? "time march of the split, then newton" : "none";
}

static void put_params(const lce_params *p, char *buf, size_t len, size_t *o)
{
    char v[64];
    for (int k = 0; k < lce_params_nkeys(); k++) {
        lce_params_format(p, k, v, sizeof v);
        lce_fmt_put(buf, len, o, "%s\t%s\n", lce_params_key(k), v);
    }
}

static void put_mode(const char *pre, const lce_stab_mode *md, char *buf, size_t len, size_t *o)
{
    lce_fmt_put(buf, len, o, "%s_sigma_per_s\t%.17g\n%s_freq_Hz\t%.17g\n%s_rod_mode\t%d\n", pre, md->re, pre,
        md->im / (2.0 * 3.14159265358979323846), pre, md->rod_mode);
    lce_fmt_put(buf, len, o, "%s_share_rod\t%.6g\n%s_share_photo\t%.6g\n%s_share_heat\t%.6g\n", pre,
        md->share_rod, pre, md->share_photo, pre, md->share_heat);
}

/* v and its error e with the digits e supports: e rounded up to one significant digit
 * (two when it starts with 1 or 2), v rounded to the same decimal.  e not finite or
 * not > 0: v with 9 digits, e as "nan" or "0". */
static void fmt_err(double v, double e, char *vs, size_t vl, char *es, size_t el)
{
    if (!(e > 0.0) || !isfinite(e) || !isfinite(v)) {
        snprintf(vs, vl, "%.9g", v);
        snprintf(es, el, e == 0.0 ? "0" : "nan");
        return;
    }
    const int ex = (int)floor(log10(e)), nd = e / pow(10.0, ex) < 3.0 ? 2 : 1;
    const int q = ex - nd + 1;   /* the decimal exponent of the last digit kept */
    const double u = pow(10.0, q), er = ceil(e / u * (1.0 - 1e-12)) * u;
    const int dec = q < 0 ? -q : 0;
    snprintf(vs, vl, "%.*f", dec, round(v / u) * u);
    snprintf(es, el, "%.*f", dec, er);
}

static const char *const EIG_COLS[] = {"sigma", "freq", "rod_mode", "share_rod", "share_photo",
                                       "share_heat", "tip_x", "tip_y", "tip_theta"};

/* The single analysis at the scene, before any file is touched.  Exit status; *out the
 * analysed state; err_re, err_im the leading eigenvalue's error (Richardson from n_s/2;
 * NAN: not estimated). */
static int analyse(const lce_params *p, lce_stab **out, double *err_re, double *err_im)
{
    char err[2048];
    int rc;
    *out = NULL;
    *err_re = *err_im = NAN;
    lce_stab *st = lce_stab_alloc(p, &rc);
    if (!st) {
        msg("cannot set up the analysis for %s (%s)", p->file, lce_strerror(rc));
        return rc == LCE_ENOMEM ? EXIT_IO : EXIT_INPUT;
    }
    rc = lce_stab_steady(st, NULL, err, sizeof err);
    if (rc != LCE_OK) {
        if (rc == LCE_EPARSE) msg("%s", err);
        else msg("%s: %s", p->file, err);
        lce_stab_free(st);
        return rc == LCE_EPARSE ? EXIT_INPUT : EXIT_SOLVER;
    }
    rc = lce_stab_linearize(st, err, sizeof err);
    if (rc == LCE_OK) rc = lce_stab_eigen(st, 1 << 30, 8);
    if (rc != LCE_OK) {
        msg("%s", rc == LCE_EPARSE ? err : lce_strerror(rc));
        lce_stab_free(st);
        return rc == LCE_EPARSE ? EXIT_INPUT : EXIT_SOLVER;
    }
    double re, im;
    const lce_stab_mode *md = lce_stab_modes(st);
    rc = lce_stab_mode_coarse(p, &md[0], &re, &im);
    if (rc == LCE_ENOMEM) {
        lce_stab_free(st);
        msg("%s", lce_strerror(rc));
        return EXIT_IO;
    }
    if (rc == LCE_OK) {
        const double r = (double)p->n_s / (p->n_s / 2), q = 1.0 / (r * r - 1.0);   /* order 2 */
        *err_re = q * fabs(md[0].re - re);
        *err_im = q * fabs(md[0].im - im);
    }
    *out = st;
    return 0;
}

/* stability.tsv and the summary lines of the single analysis.  Exit status. */
static int write_single(const lce_params *p, const lce_stab *st, double err_re, double err_im, lce_out *out,
                        char *sum, size_t len, size_t *o)
{
    const lce_stab_info *in = lce_stab_get_info(st);
    const lce_stab_mode *md = lce_stab_modes(st);
    lce_table tb = {0};
    int rc = lce_table_open(&tb, out, "stability", 9, EIG_COLS);
    for (int k = 0; rc == LCE_OK && k < in->n_modes; k++) {
        double v[9] = {md[k].re, md[k].im / (2.0 * 3.14159265358979323846), md[k].rod_mode,
                       md[k].share_rod, md[k].share_photo, md[k].share_heat, in->tip_x, in->tip_y,
                       in->tip_theta};
        lce_table_row(&tb, v);
    }
    if (lce_table_close(&tb) != LCE_OK || rc != LCE_OK) return EXIT_IO;
    lce_fmt_put(sum, len, o, "steady_method\t%s\n", steady_name(in->steady_method));
    lce_fmt_put(sum, len, o, "steady_newton_iters\t%d\nsteady_continuation_steps\t%d\nsteady_march_s\t%.9g\n",
        in->steady_iters, in->steady_substeps, in->steady_t_march);
    lce_fmt_put(sum, len, o, "steady_residual_rad\t%.3g\n", in->steady_residual);
    lce_fmt_put(sum, len, o, "tip_x\t%.17g\ntip_y\t%.17g\ntip_theta\t%.17g\n", in->tip_x, in->tip_y, in->tip_theta);
    lce_fmt_put(sum, len, o, "graze_min\t%.6g\n", in->graze);
    lce_fmt_put(sum, len, o, "unknowns_full\t%d\nunknowns_reduced\t%d\neigenvalues\t%d\n", in->n_full,
        in->n_reduced, in->n_modes);
    put_mode("leading", &md[0], sum, len, o);
    const double two_pi = 2.0 * 3.14159265358979323846;
    char sv[64], se[64], fv[64], fe[64];
    fmt_err(md[0].re, err_re, sv, sizeof sv, se, sizeof se);
    fmt_err(md[0].im / two_pi, err_im / two_pi, fv, sizeof fv, fe, sizeof fe);
    lce_fmt_put(sum, len, o, "leading_sigma_err_per_s\t%s\nleading_freq_err_Hz\t%s\n", se, fe);
    lce_fmt_put(sum, len, o, "stable\t%s\n", md[0].re < 0.0 ? "yes" : "no");
    int nw;
    const double *w = lce_stab_rod_omega(st, &nw);
    for (int k = 0; k < nw && k < 3; k++) lce_fmt_put(sum, len, o, "rod_omega_%d_rad_s\t%.17g\n", k + 1, w[k]);
    msg("%s: steady state by %s, tip (%.6g, %.6g) m; leading eigenvalue sigma %s +- %s 1/s, %s +- %s Hz (rod "
        "mode %d; errors by Richardson, n_s %d and %d): %s", p->name, steady_name(in->steady_method), in->tip_x,
        in->tip_y, sv, se, fv, fe, md[0].rod_mode, p->n_s, p->n_s / 2,
        md[0].re < 0.0 ? "stable" : "unstable");
    return 0;
}

/* --find, before any file is touched.  Exit status. */
static int find(const lce_params *p, const stab_opts *so, int grow, lce_stab_find_opts *fo,
                lce_stab_find_result *res)
{
    char err[2048];
    lce_stab_find_defaults(fo);
    snprintf(fo->key, sizeof fo->key, "%s", so->key);
    fo->lo = so->lo;
    fo->hi = so->hi;
    fo->all = so->all;
    if (so->points) fo->points = so->points;
    int rc = lce_stab_find_err(p, fo, grow, LCE_STAB_TOL_FACTOR * p->tol, res, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s", rc == LCE_EPARSE ? err : lce_strerror(rc));
        return rc == LCE_EPARSE ? EXIT_INPUT : rc == LCE_ENOMEM ? EXIT_IO : EXIT_SOLVER;
    }
    if (res->n_grid_ok == 0) {   /* a refusal, not an answer */
        msg("%s: none of the %d points of %s in [%g, %g] could be analysed: %s", p->name, res->n_grid, so->key, so->lo,
            so->hi, res->note[0] ? res->note : "no reason recorded");
        return EXIT_INPUT;
    }
    return 0;
}

/* stability.tsv (the path) and the crossings into the summary.  Exit status. */
static int write_find(const lce_params *p, const stab_opts *so, const lce_stab_find_opts *fo, int grow,
                      const lce_stab_find_result *res, lce_out *out, char *sum, size_t len, size_t *o)
{
    const char *cols[] = {"sigma", "freq", so->key, "rod_mode", "share_rod", "share_photo",
                          "share_heat", "tip_x", "tip_y", "steady_method"};
    lce_table tb = {0};
    int rc = lce_table_open(&tb, out, "stability", 10, cols);
    for (int k = 0; rc == LCE_OK && k < res->n_path; k++) {
        const lce_stab_point *pt = &res->path[k];
        if (!pt->ok) continue;
        double v[10] = {pt->lead.re, pt->lead.im / (2.0 * 3.14159265358979323846), pt->key,
                        pt->lead.rod_mode, pt->lead.share_rod, pt->lead.share_photo,
                        pt->lead.share_heat, pt->tip_x, pt->tip_y, pt->steady_method};
        lce_table_row(&tb, v);
    }
    if (lce_table_close(&tb) != LCE_OK || rc != LCE_OK) return EXIT_IO;
    static char ranges[8192];
    lce_stab_skipped_ranges(res, so->key, ranges, sizeof ranges);
    const int skipped_grid = res->n_grid - res->n_grid_ok;
    lce_fmt_put(sum, len, o, "find_key\t%s\nfind_lo\t%.17g\nfind_hi\t%.17g\nfind_points\t%d\nfind_all\t%s\n",
        so->key, so->lo, so->hi, fo->points, so->all ? "yes" : "no");
    lce_fmt_put(sum, len, o, "find_grid_n_s\t%d\nfind_rtol\t%.3g\ncrossings\t%d\n",
        p->n_s / 2 >= 2 ? p->n_s / 2 : p->n_s, fo->rtol, res->n_cross);
    const double target = LCE_STAB_TOL_FACTOR * p->tol;
    for (int c = 0; c < res->n_cross; c++) {
        char sfx[16] = "", xv[64], xe[64], fv[64], fe[64];
        if (c) snprintf(sfx, sizeof sfx, "_%d", c + 1);
        fmt_err(res->crit[c], res->crit_refined[c] ? res->crit_err[c] : fmax(res->crit_width[c], res->crit_err[c]),
                xv, sizeof xv, xe, sizeof xe);
        fmt_err(res->crit_freq[c], res->crit_freq_err[c], fv, sizeof fv, fe, sizeof fe);
        lce_fmt_put(sum, len, o, "critical_%s%s\t%s\ncritical_%s%s_err\t%s\n", so->key, sfx, xv, so->key, sfx, xe);
        lce_fmt_put(sum, len, o, "critical_freq_Hz%s\t%s\ncritical_freq_Hz%s_err\t%s\n", sfx, fv, sfx, fe);
        lce_fmt_put(sum, len, o, "critical_n_s%s\t%d\ncritical_n_s_coarse%s\t%d\n", sfx, res->crit_n_s[c], sfx,
            res->crit_n_s_coarse[c]);
        lce_fmt_put(sum, len, o, "critical_%s%s_fine\t%.17g\ncritical_%s%s_coarse\t%.17g\n", so->key, sfx,
            res->crit_fine[c], so->key, sfx, res->crit_coarse[c]);
        lce_fmt_put(sum, len, o, "critical_freq_Hz%s_fine\t%.17g\ncritical_freq_Hz%s_coarse\t%.17g\n", sfx,
            res->freq_fine[c], sfx, res->freq_coarse[c]);
        lce_fmt_put(sum, len, o, "critical_width%s\t%.3g\ncritical_direction%s\t%s\n", sfx, res->crit_width[c], sfx,
            res->crit_dir[c] > 0 ? "destabilizing (sigma rises through 0 with the key)"
                                 : "restabilizing (sigma falls through 0 with the key)");
        lce_fmt_put(sum, len, o, "critical_refined%s\t%s\n", sfx, res->crit_refined[c] ? "yes" : "no");
        if (!res->crit_refined[c] || !isfinite(res->crit_err[c]))
            lce_fmt_put(sum, len, o, "critical_note%s\t%s\n", sfx, res->cross_note[0] ? res->cross_note : "none");
        const char *dir = res->crit_dir[c] > 0 ? "destabilizing" : "restabilizing";
        if (!res->crit_refined[c])
            msg("%s: sigma changes sign (%s) within %.4g of %s = %.6g (frequency %.6g Hz), not refined: "
                "not analysable inside (%s)", p->name, dir, res->crit_width[c], so->key, res->crit[c],
                res->crit_freq[c], res->cross_note);
        else if (isfinite(res->crit_err[c]))
            msg("%s: sigma = 0 at %s = %s +- %s (frequency %s +- %s Hz, %s; Richardson from n_s %d and %d)", p->name,
                so->key, xv, xe, fv, fe, dir, res->crit_n_s[c], res->crit_n_s_coarse[c]);
        else
            msg("%s: sigma = 0 at %s = %s (frequency %s Hz, %s) on n_s %d; error not estimated: %s", p->name, so->key,
                xv, fv, dir, res->crit_n_s[c], res->cross_note);
        if (res->crit_refined[c] && isfinite(res->crit_err[c]) && target > 0.0 &&
            (res->crit_err[c] > target * fabs(res->crit[c]) || res->crit_freq_err[c] > target * fabs(res->crit_freq[c])))
            msg("warning: critical_%s%s's error %.1e and its frequency's %.1e (relative) exceed the target %.0e "
                "(%g tol) at n_s = %d (%s)", so->key, sfx, res->crit_err[c] / fabs(res->crit[c]),
                res->crit_freq_err[c] / fabs(res->crit_freq[c]), target, LCE_STAB_TOL_FACTOR, res->crit_n_s[c],
                !grow ? "n_s as set on the command line" : 2 * res->crit_n_s[c] > 128 ? "the most the analysis takes"
                : res->cross_note[0] ? res->cross_note : "a finer solve failed");
    }
    if (!res->n_cross && !skipped_grid)
        msg("%s: no crossing of sigma = 0 for %s in [%g, %g] (%d points)", p->name, so->key, so->lo, so->hi,
            res->n_grid);
    else if (!res->n_cross)
        msg("%s: no crossing of sigma = 0 for %s in [%g, %g] where analysed: %d of %d points; not analysed: %s",
            p->name, so->key, so->lo, so->hi, res->n_grid_ok, res->n_grid, ranges);
    lce_fmt_put(sum, len, o, "evaluations\t%d\nfull_eigensolves\t%d\ntracked_eigensolves\t%d\n", res->n_eval,
        res->n_full_eig, res->n_tracked);
    lce_fmt_put(sum, len, o, "steady_method_worst\t%s\ngrid_points\t%d\ngrid_analysed\t%d\nskipped\t%d\n",
        steady_name(res->steady_worst), res->n_grid, res->n_grid_ok, res->n_skipped);
    lce_fmt_put(sum, len, o, "skipped_points\t%s\nskip_note\t%s\n", ranges[0] ? ranges : "none",
        res->note[0] ? res->note : "none");
    if (res->n_skipped)
        msg("warning: %d point%s could not be analysed (%s): %s", res->n_skipped, res->n_skipped > 1 ? "s" : "", ranges,
            res->note);
    return 0;
}

/* Whether dir holds a complete stability analysis (its summary.tsv says so). */
static int holds_stability(const char *dir)
{
    char path[4200], line[512];
    snprintf(path, sizeof path, "%s/summary.tsv", dir);
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    int yes = 0;
    while (!yes && fgets(line, sizeof line, f)) yes = !strncmp(line, "analysis\tlinear stability", 25);
    fclose(f);
    return yes;
}

int cmd_stability(int argc, char **argv)
{
    if (argc < 3 || argv[2][0] == '-') {
        msg("stability needs a scene file (try --help)");
        return EXIT_INPUT;
    }
    static lce_params p, base, pa;
    static lce_stab_find_result res;
    run_opts ro;
    stab_opts so;
    memset(&so, 0, sizeof so);
    int status = load_scene(argc, argv, 2, &p, &base, &ro, stab_option, &so);
    if (status) return status;
    if (so.all && !so.find) { msg("--find-all needs --find KEY=LO:HI"); return EXIT_INPUT; }
    char err[2048], dir[4096], chosen[1024];
    if (lce_stab_applies(&p, err, sizeof err) != LCE_OK) { msg("%s", err); return EXIT_INPUT; }
    int grow = 0, rc = lce_stab_choose(&p, &pa, &grow, chosen, sizeof chosen);
    if (rc != LCE_OK) {
        msg("%s: the analysis' discretization (%s): %s", p.file, chosen, lce_strerror(rc));
        return rc == LCE_ENOMEM ? EXIT_IO : EXIT_INPUT;
    }
    if (!grow && pa.tol > 0.0 && lce_stab_ns_error(pa.n_s) > LCE_STAB_TOL_FACTOR * pa.tol)
        msg("warning: n_s = %d is coarse for a critical value (~%.0e relative on a uniform mesh; target %.0e = "
            "%g tol): the error stated is Richardson's from n_s = %d", pa.n_s, lce_stab_ns_error(pa.n_s),
            LCE_STAB_TOL_FACTOR * pa.tol, LCE_STAB_TOL_FACTOR, pa.n_s / 2);
    const time_t start = time(NULL);
    /* the analysis first: a refusal touches no folder */
    const double c0 = cpu_seconds(), w0 = wall_now();
    lce_stab *st = NULL;
    lce_stab_find_opts fo;
    double err_re = NAN, err_im = NAN;
    status = so.find ? find(&pa, &so, grow, &fo, &res) : analyse(&pa, &st, &err_re, &err_im);
    const double cpu = cpu_seconds() - c0, wall = wall_now() - w0;
    if (status) return status;
    if (ro.out) snprintf(dir, sizeof dir, "%s", ro.out);
    else {
        default_dir(&p, &base, dir, sizeof dir - 16);
        strcat(dir, "-stability");
    }
    lce_out *out = NULL;
    lce_out_opts oo = {0};
    /* an earlier analysis is redone (the old files stay until the new ones are complete) */
    oo.force = ro.force || holds_stability(dir);
    rc = lce_out_open(&out, dir, &oo, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s", err);
        lce_stab_free(st);
        return rc == LCE_EBUSY ? EXIT_BUSY : EXIT_IO;
    }
    static char sum[262144];
    size_t o = 0;
    int n = provenance(sum, sizeof sum, argc, argv, &pa, lce_out_run_id(out), start);
    if (n > 0) o = (size_t)n;
    put_params(&pa, sum, sizeof sum, &o);
    lce_fmt_put(sum, sizeof sum, &o, "discretization_chosen\t%s\n", chosen);
    status = so.find ? write_find(&pa, &so, &fo, grow, &res, out, sum, sizeof sum, &o)
                     : write_single(&pa, st, err_re, err_im, out, sum, sizeof sum, &o);
    lce_fmt_put(sum, sizeof sum, &o, "analysis\tlinear stability of the steady lit equilibrium (docs/stability.md)\n");
    lce_fmt_put(sum, sizeof sum, &o, "eigensolver\tdgeev (balanced) on the reduced ODE, the leading eigenvalues "
                             "polished by inverse iteration on its pencil (M_r not inverted); --find: tracked the "
                             "same way in Brent's method\n");
    lce_fmt_put(sum, sizeof sum, &o, "cpu_s\t%.6g\nwall_s\t%.6g\n", cpu, wall);
    lce_fmt_put(sum, sizeof sum, &o, "status\t%s\n", status ? "failed" : "complete");
    if (o >= sizeof sum) { msg("summary.tsv: text too long"); status = status ? status : EXIT_IO; }
    if (lce_out_finish(out, sum, status == 0, err, sizeof err) != LCE_OK) {
        msg("%s", err);
        if (!status) status = EXIT_IO;
    }
    if (!status) msg("%s: output in %s", p.name, dir);
    lce_out_close(out);
    lce_stab_free(st);
    return status;
}
