/* test_sweep.c -- the sweep specification (grid, values, canonical text, refusals with
 * the line named) and `lcebeam sweep` / `collect` through the binary: one folder per
 * point, sweep.tsv, resume, a failed point as a row, SIGTERM, a changed spec refused. */
#include <check.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sweep.h"
#include "util_check.h"
#include "util_scene.h"

static void nap_ms(int ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static lce_sweep_spec *parse(const char *text, char *err, int *rc)
{
    lce_sweep_spec *s = NULL;
    *rc = lce_sweep_spec_parse("t.sweep", text, strlen(text), &s, err, 512);
    return s;
}

START_TEST(grid_and_values)
{
    char err[512], v[64];
    int rc;
    lce_sweep_spec *s = parse("# a map\nscene = oscill\nJ = log(500, 2e4, 4)\nalpha = lin(0, 1, 5)\n"
                              "damping = 0.5\neffects = both, chemical\n", err, &rc);
    ck_assert_msg(rc == LCE_OK, "%s", err);
    ck_assert_str_eq(s->scene, "oscill");
    ck_assert_int_eq(s->n_lines, 4);
    ck_assert(s->n_points == 40.0);
    /* lin: exact ends, shortest text that reads back */
    const char *lin[5] = {"0", "0.25", "0.5", "0.75", "1"};
    for (int j = 0; j < 5; j++) {
        lce_sweep_line_value(&s->line[1], j, v, sizeof v);
        ck_assert_str_eq(v, lin[j]);
    }
    /* log: ends exact, the ratio constant */
    double x[4];
    for (int j = 0; j < 4; j++) {
        lce_sweep_line_value(&s->line[0], j, v, sizeof v);
        x[j] = strtod(v, NULL);
    }
    ck_assert(x[0] == 500 && x[3] == 2e4);
    ck_assert_double_eq_tol(x[1] / x[0], pow(40.0, 1.0 / 3), 4e-15);
    ck_assert_double_eq_tol(x[2] / x[1], pow(40.0, 1.0 / 3), 4e-15);
    ck_assert(!lce_sweep_line_is_axis(&s->line[2]) && lce_sweep_line_is_axis(&s->line[3]));
    lce_sweep_line_value(&s->line[3], 1, v, sizeof v);
    ck_assert_str_eq(v, "chemical");
    /* the first axis slowest: point 17 = J index 1, alpha 3, effects 1 */
    ck_assert_int_eq(lce_sweep_coord(s, 17, 0), 1);
    ck_assert_int_eq(lce_sweep_coord(s, 17, 1), 3);
    ck_assert_int_eq(lce_sweep_coord(s, 17, 2), 0);
    ck_assert_int_eq(lce_sweep_coord(s, 17, 3), 1);
    /* canonical text: parses back to the same text */
    char a[2048], b[2048];
    int n = lce_sweep_spec_write(s, "oscill.scene", a, sizeof a);
    ck_assert(n > 0 && n < (int)sizeof a);
    ck_assert_int_eq(lce_sweep_spec_write(s, "oscill.scene", NULL, 0), n);
    ck_assert_str_eq(a, "scene = oscill.scene\nJ = log(500, 20000, 4)\nalpha = lin(0, 1, 5)\n"
                        "damping = 0.5\neffects = both, chemical\n");
    lce_sweep_spec *s2 = parse(a, err, &rc);
    ck_assert_msg(rc == LCE_OK, "%s", err);
    lce_sweep_spec_write(s2, "oscill.scene", b, sizeof b);
    ck_assert_str_eq(a, b);
    lce_sweep_spec_free(s2);
    lce_sweep_spec_free(s);
}
END_TEST

/* Each text is refused with LCE_EPARSE and a message containing `want`. */
static void refused(const char *text, const char *want)
{
    char err[512] = "";
    int rc;
    lce_sweep_spec *s = parse(text, err, &rc);
    ck_assert_msg(rc == LCE_EPARSE && !s, "accepted: %s", text);
    ck_assert_msg(strstr(err, want), "message '%s' lacks '%s'", err, want);
    ck_assert_msg(!strncmp(err, "t.sweep", 7) && !strchr(err, '\n'), "shape: %s", err);
}

START_TEST(refusals)
{
    refused("scene = bend\nJJ = 1, 2\n", "t.sweep:2: key 'JJ': unknown key");
    refused("scene = bend\nJ = 1,, 2\n", "t.sweep:2: key 'J': empty list item 2");
    refused("scene = bend\nJ = 1, 2,\n", "empty list item 3");
    refused("scene = bend\nJ = \n", "t.sweep:2: key 'J': missing value");
    refused("scene = bend\nJ = lin(1, 2, 0)\n", "count 0 gives an empty axis");
    refused("scene = bend\nJ = log(0, 2, 3)\n", "log(a, b, n) needs a > 0 and b > 0");
    refused("scene = bend\nJ = lin(1, 2)\n", "three numbers");
    refused("scene = bend\nJ = lin(1, 2, 2.5)\n", "whole number");
    refused("scene = bend\nJ = lin(1, x, 3)\n", "finite decimal");
    refused("scene = bend\nJ = 1e3 2e3\n", "space inside value 1");
    refused("scene = bend\nJ = 1\nJ = 2\n", "t.sweep:3: key 'J': duplicate key (first set on line 2)");
    refused("J = 1, 2\n", "t.sweep: no 'scene = NAME' line");
    refused("scene = bend, oscill\n", "one scene per sweep");
    refused("scene = bend\nJ 1\n", "t.sweep:2: missing '='");
    refused("scene = bend\n\x01J = 1\n", "control character");
}
END_TEST

START_TEST(points_validated)
{
    /* every point through the scene's own checks, the spec line and the point named */
    char err[1024];
    int rc;
    lce_params base;
    load(&base, "photostress");
    lce_sweep_spec *s = parse("scene = photostress\nJ = 400, 1000\nn_s = 40, 2\n", err, &rc);
    ck_assert_int_eq(rc, LCE_OK);
    ck_assert_int_eq(lce_sweep_validate(s, &base, 0, err, sizeof err), LCE_EPARSE);
    fprintf(stderr, "bad point: %s\n", err);
    ck_assert(strstr(err, "t.sweep:3: key 'n_s': 2 elements") && strstr(err, "(point 1: J=400, n_s=2)"));
    lce_sweep_spec_free(s);
    s = parse("scene = photostress\neffects = both, lin(0, 1, 2)\n", err, &rc);
    ck_assert_int_eq(rc, LCE_EPARSE); /* a range inside a list is not a word */
    s = parse("scene = photostress\neffects = both, chemical, heat\n", err, &rc);
    ck_assert_int_eq(rc, LCE_OK);
    ck_assert_int_eq(lce_sweep_validate(s, &base, 0, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "t.sweep:2: key 'effects': unknown word 'heat'") && strstr(err, "point 2"), "%s", err);
    lce_sweep_spec_free(s);
    /* a cross-key check blames the later of two keys: the spec's */
    s = parse("scene = photostress\nlit_from = 0.2, 0.7\n", err, &rc);
    ck_assert_int_eq(lce_sweep_validate(s, &base, 0, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "t.sweep:2: key 'lit_from': lit_from (0.7) must be less than lit_to"), "%s", err);
    lce_sweep_spec_free(s);
    /* size: 1e6 + 1 points need yes */
    s = parse("scene = bend\nJ = lin(1, 2, 1001)\nalpha = lin(0, 1, 1000)\n", err, &rc);
    ck_assert_int_eq(rc, LCE_OK);
    ck_assert(s->n_points == 1001000.0);
    ck_assert_int_eq(lce_sweep_validate(s, &base, 0, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "1001000 points (J (1001, line 2) x alpha (1000, line 3)): more than 1000000 needs --yes"),
                  "%s", err);
    lce_sweep_spec_free(s);
    s = parse("scene = bend\nJ = lin(1, 2, 100000)\nalpha = lin(0, 1, 100000)\n", err, &rc);
    ck_assert_int_eq(lce_sweep_validate(s, &base, 1, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "is more than 1000000000"), "%s", err);
    lce_sweep_spec_free(s);
}
END_TEST

START_TEST(scene_lookup)
{
    char err[512], path[600];
    int rc;
    lce_sweep_spec *s = NULL;
    const char *t = "scene = bend\n";
    rc = lce_sweep_spec_parse("data/x.sweep", t, strlen(t), &s, err, sizeof err);
    ck_assert_int_eq(rc, LCE_OK);
    ck_assert_int_eq(lce_sweep_scene_path(s, path, sizeof path, err, sizeof err), LCE_OK);
    ck_assert_str_eq(path, "data/bend.scene"); /* beside the spec */
    lce_sweep_spec_free(s);
    rc = lce_sweep_spec_parse("/nowhere/x.sweep", t, strlen(t), &s, err, sizeof err);
    ck_assert_int_eq(lce_sweep_scene_path(s, path, sizeof path, err, sizeof err), LCE_OK);
    ck_assert_str_eq(path, "data/bend.scene"); /* then data/ */
    lce_sweep_spec_free(s);
    t = "scene = ../data/oscill.scene\n";
    rc = lce_sweep_spec_parse("tests/x.sweep", t, strlen(t), &s, err, sizeof err);
    ck_assert_int_eq(lce_sweep_scene_path(s, path, sizeof path, err, sizeof err), LCE_OK);
    ck_assert_str_eq(path, "tests/../data/oscill.scene"); /* relative to the spec */
    lce_sweep_spec_free(s);
    t = "scene = nosuch\n";
    rc = lce_sweep_spec_parse("data/x.sweep", t, strlen(t), &s, err, sizeof err);
    ck_assert_int_eq(lce_sweep_scene_path(s, path, sizeof path, err, sizeof err), LCE_EPARSE);
    ck_assert_str_eq(err, "data/x.sweep:1: key 'scene': no scene 'nosuch' (tried data/nosuch.scene and data/nosuch.scene)");
    lce_sweep_spec_free(s);
}
END_TEST

/* ---- through the binary ------------------------------------------------------------ */

static char bin[PATH_MAX], root[PATH_MAX], tmp[PATH_MAX];
static void setup(void) { bin_setup(bin, root, tmp, "sweep"); }
static void teardown(void) { bin_teardown(tmp); }

static int lcebeam(const char *const *args, char *errtext, size_t len)
{
    char po[PATH_MAX + 16], pe[PATH_MAX + 16];
    snprintf(po, sizeof po, "%s/out.txt", tmp);
    snprintf(pe, sizeof pe, "%s/err.txt", tmp);
    int st = bin_wait(bin_spawn(bin, root, args, po, pe));
    size_t n;
    char *e = read_all(pe, &n);
    if (errtext) snprintf(errtext, len, "%s", e ? e : "");
    free(e);
    return st;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs(text, f);
    fclose(f);
}

/* Column c (0-based) of data row r of sweep.tsv. */
static void tsv_cell(const char *text, int r, int c, char *out, size_t len)
{
    const char *p = strchr(text, '\n') + 1;
    for (int k = 0; k < r; k++) p = strchr(p, '\n') + 1;
    for (int k = 0; k < c; k++) p = strchr(p, '\t') + 1;
    size_t n = strcspn(p, "\t\n");
    snprintf(out, len, "%.*s", (int)(n < len ? n : len - 1), p);
}

START_TEST(serial_resume_and_failure)
{
    char spec[PATH_MAX + 32], dir[PATH_MAX + 32], e[8192], path[PATH_MAX + 64], v[256];
    snprintf(spec, sizeof spec, "%s/t.sweep", tmp);
    snprintf(dir, sizeof dir, "%s/sw", tmp);
    /* point 1 fails: the split cannot converge in one pass and dt_min stops the retry */
    write_file(spec, "scene = bend\nt_end = 0.5\ndt_min = 0.04\nsplit_max = 30, 1\nJ = 200, 400\n");
    char spec_arg[PATH_MAX + 64];
    snprintf(spec_arg, sizeof spec_arg, "%s", spec);
    /* the scene is looked up beside the spec, then in data/ of the working folder */
    const char *args[] = {"sweep", spec_arg, "--out", dir, "--engine", "serial", NULL};
    int st = lcebeam(args, e, sizeof e);
    fprintf(stderr, "%s", e);
    ck_assert_int_eq(st, 3); /* some point failed */
    /* each failure said as it happens, before the end's summary, with the run's message */
    const char *said = strstr(e, "lcebeam: point 0002 failed: lcebeam: bend.scene: step rejected down to dt_min");
    ck_assert_msg(said && said < strstr(e, "4 points: 2 complete, 2 failed"), "%s", e);
    snprintf(path, sizeof path, "%s/sweep.tsv", dir);
    size_t n;
    char *t = read_all(path, &n);
    ck_assert_ptr_nonnull(t);
    static const char head[] = "# id\tsplit_max\tJ\tstatus\twall_s\tcpu_s\thost\trun_id\tt_reached\tsteps\tosc_state";
    ck_assert_msg(!strncmp(t, head, sizeof head - 1), "%s", t);
    /* issue 22's columns, before the message */
    ck_assert_msg(strstr(t, "\tosc_W_diss_cycle_J\tosc_freq_err_Hz\tosc_amp_err_m\tosc_amp_limit_m\t"
                            "osc_amp_limit_err_m\tosc_settle_s\tmessage\n"), "%s", t);
    /* the first axis slowest: rows 2, 3 have split_max = 1 */
    tsv_cell(t, 0, 3, v, sizeof v);
    ck_assert_str_eq(v, "complete");
    tsv_cell(t, 2, 3, v, sizeof v);
    ck_assert_str_eq(v, "failed");
    tsv_cell(t, 3, 1, v, sizeof v);
    ck_assert_str_eq(v, "1");
    tsv_cell(t, 2, 23, v, sizeof v); /* the run's own message (the last column), the folder's path dropped */
    ck_assert_msg(strstr(v, "stage 'split iteration' failed") && !strstr(v, tmp), "%s", v);
    free(t);
    /* each point is a normal run, reproducible with its command */
    snprintf(path, sizeof path, "%s/points/0000/command", dir);
    t = read_all(path, &n);
    ck_assert_msg(t && strstr(t, " run ") && strstr(t, "--set split_max=30 --set J=200 --out "), "%s", t);
    free(t);
    /* lean by default: a complete point keeps its summary (and its record), not its
     * history or checkpoint; a failed one keeps everything it wrote */
    ck_assert(!exists(dir, "points/0001/history.tsv") && exists(dir, "points/0001/summary.tsv"));
    ck_assert(!exists(dir, "points/0001/checkpoint.bin") && exists(dir, "points/0001/point.tsv"));
    ck_assert(exists(dir, "points/0002/history.partial.tsv"));
    /* resume: complete points are kept (their files untouched), the failed ones rerun */
    struct stat s0, s1;
    snprintf(path, sizeof path, "%s/points/0000/summary.tsv", dir);
    stat(path, &s0);
    st = lcebeam(args, e, sizeof e);
    ck_assert_int_eq(st, 3);
    ck_assert_msg(strstr(e, "4 points, 2 to run"), "%s", e);
    /* a failed point starts again from t = 0, not from the state it failed at */
    snprintf(path, sizeof path, "%s/points/0002/point.tsv", dir);
    t = read_all(path, &n);
    ck_assert_msg(t && strstr(t, "\nstatus\tfailed\n") && strstr(t, "\ncontinued\t0\n"), "%s", t);
    free(t);
    snprintf(path, sizeof path, "%s/points/0000/summary.tsv", dir);
    stat(path, &s1);
    ck_assert(s0.st_mtim.tv_sec == s1.st_mtim.tv_sec && s0.st_mtim.tv_nsec == s1.st_mtim.tv_nsec);
    /* collect alone gives the same table */
    const char *cargs[] = {"collect", dir, NULL};
    ck_assert_int_eq(lcebeam(cargs, e, sizeof e), 3);
    /* a changed spec over the folder: refused, nothing run */
    write_file(spec, "scene = bend\nt_end = 0.5\ndt_min = 0.04\nsplit_max = 30, 2\nJ = 200, 400\n");
    st = lcebeam(args, e, sizeof e);
    ck_assert_int_eq(st, 2);
    ck_assert_msg(strstr(e, "holds a different sweep (sweep.spec line 4: 'split_max = 30, 1', now 'split_max = 30, 2')"), "%s", e);
    /* a bad spec line: exit 2, line named, no folder made */
    write_file(spec, "scene = bend\nt_end = 0.5\nJ = 200, -1\n");
    snprintf(dir, sizeof dir, "%s/sw2", tmp);
    const char *args2[] = {"sweep", spec_arg, "--out", dir, NULL};
    st = lcebeam(args2, e, sizeof e);
    ck_assert_int_eq(st, 2);
    ck_assert_msg(strstr(e, "t.sweep:3: key 'J': -1 out of range") && strstr(e, "(point 1: J=-1)"), "%s", e);
    ck_assert(access(dir, F_OK) != 0);
}
END_TEST

START_TEST(sigterm_interrupts_a_point)
{
    char spec[PATH_MAX + 32], dir[PATH_MAX + 32], e[8192], path[PATH_MAX + 64], v[256];
    char po[PATH_MAX + 16], pe[PATH_MAX + 16];
    snprintf(spec, sizeof spec, "%s/t.sweep", tmp);
    snprintf(dir, sizeof dir, "%s/sw", tmp);
    write_file(spec, "scene = oscill\nt_end = 5, 0.02\ndt_shape = 0\n");
    const char *args[] = {"sweep", spec, "--out", dir, "--engine", "serial", NULL};
    snprintf(po, sizeof po, "%s/o.txt", tmp);
    snprintf(pe, sizeof pe, "%s/e.txt", tmp);
    pid_t pid = bin_spawn(bin, root, args, po, pe);
    snprintf(path, sizeof path, "%s/points/0000/run.log", dir);
    for (int k = 0; k < 200 && access(path, F_OK) != 0; k++) nap_ms(10);
    nap_ms(100);
    kill(pid, SIGTERM);
    ck_assert_int_eq(bin_wait(pid), 143);
    snprintf(path, sizeof path, "%s/sweep.tsv", dir);
    size_t n;
    char *t = read_all(path, &n);
    ck_assert_ptr_nonnull(t);
    tsv_cell(t, 0, 2, v, sizeof v);
    ck_assert_str_eq(v, "interrupted");
    tsv_cell(t, 1, 2, v, sizeof v);
    ck_assert_str_eq(v, "pending");
    /* every row whole: as many tabs in each line as in the header */
    int tabs[3] = {0}, line = 0;
    for (const char *c = t; *c && line < 3; c++) {
        if (*c == '\t') tabs[line]++;
        if (*c == '\n') line++;
    }
    ck_assert_int_eq(line, 3);
    ck_assert(tabs[0] == tabs[1] && tabs[1] == tabs[2]);
    free(t);
    /* resume reruns the interrupted point, runs the pending one */
    ck_assert_int_eq(lcebeam(args, e, sizeof e), 0);
    ck_assert_msg(strstr(e, "2 points, 2 to run") && strstr(e, "2 complete"), "%s", e);
}
END_TEST

/* ---- keep, continuing an interrupted point, bytes a point ------------------------------ */

/* Rows of a table without its '#' lines (the run id is in line 2). */
static char *rows_of(const char *path)
{
    size_t n;
    char *t = read_all(path, &n);
    if (!t) return NULL;
    size_t o = 0;
    for (char *line = t; *line;) {
        char *end = strchr(line, '\n');
        size_t l = end ? (size_t)(end - line) + 1 : strlen(line);
        if (line[0] != '#') { memmove(t + o, line, l); o += l; }
        line += l;
    }
    t[o] = '\0';
    return t;
}

static long lines_of(const char *path)
{
    size_t n;
    char *t = read_all(path, &n);
    long k = 0;
    for (char *c = t; c && *c; c++) k += *c == '\n';
    free(t);
    return t ? k : -1;
}

START_TEST(interrupted_point_continues_bit_identical)
{
    /* a point interrupted with SIGTERM continues from its checkpoint on resume (`run
     * --continue`), and its history equals, row for row and bit for bit, the history of
     * the same point run without interruption; keep = history keeps history.tsv and
     * drops the shapes */
    char spec[PATH_MAX + 32], dir[PATH_MAX + 32], ref[PATH_MAX + 32], e[16384], path[PATH_MAX + 64];
    char po[PATH_MAX + 16], pe[PATH_MAX + 16];
    snprintf(spec, sizeof spec, "%s/k.sweep", tmp);
    snprintf(dir, sizeof dir, "%s/kc", tmp);
    snprintf(ref, sizeof ref, "%s/kr", tmp);
    write_file(spec, "scene = oscill\nkeep = history\nt_end = 3\ndt_shape = 0.5\nJ = 1e4, 2e4\n");
    const char *args[] = {"sweep", spec, "--out", dir, "--engine", "serial", NULL};
    const char *rargs[] = {"sweep", spec, "--out", ref, "--engine", "serial", NULL};
    ck_assert_msg(lcebeam(rargs, e, sizeof e) == 0, "%s", e);
    snprintf(po, sizeof po, "%s/o.txt", tmp);
    snprintf(pe, sizeof pe, "%s/e.txt", tmp);
    pid_t pid = bin_spawn(bin, root, args, po, pe);
    /* until point 0 has 1000 of its 3001 rows and a checkpoint */
    snprintf(path, sizeof path, "%s/points/0000/history.partial.tsv", dir);
    for (int k = 0; k < 3000 && lines_of(path) < 1002; k++) nap_ms(10);
    ck_assert_int_ge(lines_of(path), 1002);
    kill(pid, SIGTERM);
    ck_assert_int_eq(bin_wait(pid), 143);
    ck_assert(exists(dir, "points/0000/checkpoint.partial.bin"));
    ck_assert_msg(lcebeam(args, e, sizeof e) == 0, "%s", e);
    fprintf(stderr, "%s", e);
    snprintf(path, sizeof path, "%s/points/0000/point.tsv", dir);
    size_t n;
    char *rec = read_all(path, &n);
    ck_assert_msg(rec && strstr(rec, "\ncontinued\t1\n"), "%s", rec ? rec : "no point.tsv");
    free(rec);
    snprintf(path, sizeof path, "%s/points/0000/summary.tsv", dir);
    char *sum = read_all(path, &n);
    ck_assert_msg(sum && strstr(sum, "\ncontinued_from\t") && strstr(sum, "\nstatus\tcomplete\n"), "%s", sum);
    /* the osc_* metrics too: the continued run's summary has the uninterrupted one's */
    snprintf(path, sizeof path, "%s/points/0000/summary.tsv", ref);
    char *rsum = read_all(path, &n);
    ck_assert_ptr_nonnull(rsum);
    const char *keys[] = {"\nosc_state\t", "\nosc_freq_Hz\t", "\nosc_amp_m\t", "\nosc_growth_per_s\t", NULL};
    for (int k = 0; keys[k]; k++) {
        const char *a = strstr(sum, keys[k]), *b = strstr(rsum, keys[k]);
        ck_assert_msg(a && b, "%s missing", keys[k] + 1);
        size_t la = strcspn(a + 1, "\n"), lb = strcspn(b + 1, "\n");
        ck_assert_msg(la == lb && !memcmp(a, b, la), "%.*s against %.*s", (int)la, a + 1, (int)lb, b + 1);
    }
    free(sum);
    free(rsum);
    char pa[PATH_MAX + 64], pb[PATH_MAX + 64];
    snprintf(pa, sizeof pa, "%s/points/0000/history.tsv", dir);
    snprintf(pb, sizeof pb, "%s/points/0000/history.tsv", ref);
    char *ra = rows_of(pa), *rb = rows_of(pb);
    ck_assert_msg(ra && rb, "history.tsv kept with keep = history");
    long rows = 0;
    for (char *c = ra; *c; c++) rows += *c == '\n';
    ck_assert_int_eq(rows, 3001);
    ck_assert_msg(!strcmp(ra, rb), "the continued point's history differs from the uninterrupted one's");
    free(ra);
    free(rb);
    /* keep = history: the shapes and the checkpoint go */
    ck_assert(!exists(dir, "points/0000/shapes.tsv") && !exists(ref, "points/0001/shapes.tsv"));
    ck_assert(!exists(dir, "points/0000/checkpoint.bin") && exists(ref, "points/0001/history.tsv"));
    /* the keep line is part of the sweep: the canonical spec has it */
    snprintf(path, sizeof path, "%s/sweep.spec", dir);
    char *cs = read_all(path, &n);
    ck_assert_msg(cs && strstr(cs, "\nkeep = history\n"), "%s", cs);
    free(cs);
}
END_TEST

/* Bytes of the files in folder d (not below). */
static long folder_bytes(const char *d)
{
    DIR *dd = opendir(d);
    if (!dd) return -1;
    long b = 0;
    struct dirent *e;
    char path[2 * PATH_MAX];
    while ((e = readdir(dd))) {
        struct stat st;
        snprintf(path, sizeof path, "%s/%.*s", d, (int)(PATH_MAX - 1), e->d_name);
        if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) b += (long)st.st_size;
    }
    closedir(dd);
    return b;
}

START_TEST(bytes_a_point_at_the_defaults)
{
    /* the default keeps a point's summary, record, command and log: a few kB, whatever
     * the run's history (oscill over 1 s: 1001 rows, ~380 kB, and 3 snapshots) */
    char spec[PATH_MAX + 32], dir[PATH_MAX + 32], e[8192], path[PATH_MAX + 64];
    snprintf(spec, sizeof spec, "%s/b.sweep", tmp);
    snprintf(dir, sizeof dir, "%s/bp", tmp);
    write_file(spec, "scene = oscill\nt_end = 1\nJ = 1e4, 2e4\n");
    const char *args[] = {"sweep", spec, "--out", dir, "--engine", "serial", NULL};
    ck_assert_msg(lcebeam(args, e, sizeof e) == 0, "%s", e);
    for (int id = 0; id < 2; id++) {
        snprintf(path, sizeof path, "%s/points/%04d", dir, id);
        long b = folder_bytes(path);
        fprintf(stderr, "sweep: point %d keeps %ld bytes at the defaults\n", id, b);
        ck_assert_int_gt(b, 1000);
        ck_assert_int_lt(b, 16384);
        ck_assert(!exists(path, "history.tsv") && !exists(path, "shapes.tsv") && !exists(path, "profiles.tsv") &&
                  !exists(path, "checkpoint.bin") && exists(path, "summary.tsv"));
    }
    /* keep: a bad word is a located error */
    write_file(spec, "scene = oscill\nt_end = 1\nkeep = history, everything\n");
    ck_assert_int_eq(lcebeam(args, e, sizeof e), 2);
    ck_assert_msg(strstr(e, "b.sweep:3: key 'keep': 'everything' is not one of summary, history, shapes, checkpoint, all"),
                  "%s", e);
}
END_TEST

/* ---- the layout of a Slurm job array ------------------------------------------------- */

static lce_sweep *folder(const char *name, const char *text)
{
    char spec[PATH_MAX + 32], dir[PATH_MAX + 32], err[1024], scene[4096];
    snprintf(spec, sizeof spec, "%s/%s.sweep", tmp, name);
    snprintf(dir, sizeof dir, "%s/%s", tmp, name);
    write_file(spec, text);
    lce_sweep_spec *s = NULL;
    ck_assert_msg(lce_sweep_spec_read(spec, &s, err, sizeof err) == LCE_OK, "%s", err);
    char cwd[PATH_MAX];
    ck_assert_ptr_nonnull(getcwd(cwd, sizeof cwd));
    ck_assert_int_eq(chdir(root), 0); /* data/NAME.scene */
    ck_assert_msg(lce_sweep_scene_path(s, scene, sizeof scene, err, sizeof err) == LCE_OK, "%s", err);
    lce_sweep *w = NULL;
    ck_assert_msg(lce_sweep_open_new(dir, s, scene, bin, &w, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(chdir(cwd), 0);
    lce_sweep_spec_free(s);
    return w;
}

START_TEST(slurm_tasks_balanced)
{
    lce_sweep *w = folder("lay", "scene = oscill\nt_end = 1\nJ = lin(1e3, 1e4, 100)\n");
    long idx[100], m = 0;
    /* the case: 100 points, a 60-s task of 0.87-s points is 69 of them; --jobs 2
     * made tasks of 69 and 31 */
    lce_sweep_slurm_opts o = {0};
    o.est_point_s = 0.87;
    o.task_s = 60;
    o.throttle = 2;
    for (int k = 0; k < 100; k++) idx[k] = k;
    ck_assert_int_eq(lce_sweep_slurm_layout(w, idx, 100, &o, &m), LCE_OK);
    ck_assert_int_eq(m, 2); /* entries [0, 50) and [50, 100) */
    /* 40-point tasks would be 3; on 2 slots the third would run alone: 4 tasks of 25 */
    o.est_point_s = 1.5;
    ck_assert_int_eq(lce_sweep_slurm_layout(w, idx, 100, &o, &m), LCE_OK);
    ck_assert_int_eq(m, 4);
    o.throttle = 3;
    ck_assert_int_eq(lce_sweep_slurm_layout(w, idx, 100, &o, &m), LCE_OK);
    ck_assert_int_eq(m, 3);
    /* an explicit --batch is kept: ceil(100 / 30) = 4 tasks whatever the slots */
    o.batch = 30;
    ck_assert_int_eq(lce_sweep_slurm_layout(w, idx, 100, &o, &m), LCE_OK);
    ck_assert_int_eq(m, 4);
    int seen[100] = {0};
    for (int k = 0; k < 100; k++) seen[idx[k]]++;
    for (int k = 0; k < 100; k++) ck_assert_int_eq(seen[k], 1);
    lce_sweep_free(w);

    /* costs: t_end 0.5 .. 8 s, two points each; two tasks of 5 in index order would be
     * 0.5+0.5+1+1+2 against 2+4+4+8+8 s; dealt longest first in snake order their
     * estimated costs differ by less than the largest point's */
    w = folder("cost", "scene = oscill\nt_end = 0.5, 1, 2, 4, 8\nJ = 1e3, 2e3\n");
    lce_sweep_slurm_opts c = {0};
    c.batch = 5;
    long id2[10], m2 = 0;
    for (int k = 0; k < 10; k++) id2[k] = k;
    ck_assert_int_eq(lce_sweep_slurm_layout(w, id2, 10, &c, &m2), LCE_OK);
    ck_assert_int_eq(m2, 2);
    static lce_params base, p;
    char err[1024];
    lce_params_defaults(&base);
    ck_assert_int_eq(lce_params_read_file(&base, w->scene, err, sizeof err), LCE_OK);
    double cost[2] = {0, 0}, big = 0;
    for (int k = 0; k < 10; k++) {
        ck_assert_int_eq(lce_sweep_point_params(w->spec, &base, id2[k], &p, err, sizeof err), LCE_OK);
        double e = lce_sweep_cost_estimate(&p);
        cost[k >= 5] += e;
        if (e > big) big = e;
    }
    fprintf(stderr, "slurm layout: task costs %.3g and %.3g s (largest point %.3g s)\n", cost[0], cost[1], big);
    ck_assert(fabs(cost[0] - cost[1]) < big);
    lce_sweep_free(w);
}
END_TEST

/* ---- the progress tally ------------------------------------------------------------------ */

START_TEST(progress_counts_each_point_once)
{
    lce_sweep *w = folder("tal", "scene = oscill\nt_end = 1\nJ = 1e3, 2e3, 3e3, 4e3, 5e3, 6e3\n");
    long idx[4] = {0, 1, 2, 3};
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/progress.log", w->dir);
    write_file(path, "0004\tcomplete\t1.0\n"); /* before the launch: not counted */
    lce_sweep_tally t;
    ck_assert_int_eq(lce_sweep_tally_init(&t, w, idx, 4), LCE_OK);
    ck_assert_int_eq(t.total, 4);
    FILE *f = fopen(path, "a");
    fputs("0000\tcomplete\t1.0\n0001\tinterrupted\t0.5\n", f);
    fclose(f);
    lce_sweep_tally_read(&t, w, NULL, NULL, 1.0);
    /* an interrupted point is not a failed one */
    ck_assert(t.done == 2 && t.complete == 1 && t.interrupted == 1 && t.failed == 0);
    f = fopen(path, "a");
    /* point 1 rerun (a requeued task), point 5 of another launch, point 2 failed twice
     * (a second job over the same points), a line being written */
    fputs("0001\tcomplete\t1.0\n0005\tfailed\t1.0\n0002\tfailed\t1.0\n0002\tfailed\t1.0\n0003\tcompl", f);
    fclose(f);
    lce_sweep_tally_read(&t, w, NULL, NULL, 2.0);
    ck_assert(t.done == 3 && t.complete == 2 && t.interrupted == 0 && t.failed == 1);
    f = fopen(path, "a");
    fputs("ete\t1.0\n0003\tcomplete\t1.0\n0000\tcomplete\t1.0\n", f);
    fclose(f);
    lce_sweep_tally_read(&t, w, NULL, NULL, 3.0);
    ck_assert(t.done == 4 && t.complete == 3 && t.failed == 1 && t.done <= t.total);
    lce_sweep_tally_free(&t);
    lce_sweep_free(w);
}
END_TEST

/* ---- the lock covers a Slurm job still in the queue (a stand-in squeue) ----------------- */

START_TEST(live_slurm_job_blocks_a_second_sweep)
{
    char spec[PATH_MAX + 32], dir[PATH_MAX + 32], e[8192], path[PATH_MAX + 64], fake[PATH_MAX + 32];
    snprintf(spec, sizeof spec, "%s/l.sweep", tmp);
    snprintf(dir, sizeof dir, "%s/lj", tmp);
    snprintf(fake, sizeof fake, "%s/fakebin", tmp);
    write_file(spec, "scene = oscill\nt_end = 0.05\nJ = 1e4, 2e4\n");
    ck_assert_int_eq(mkdir(fake, 0755), 0);
    /* job 77 runs, job 78 has ended long ago (the controller no longer knows it) */
    snprintf(path, sizeof path, "%s/squeue", fake);
    write_file(path, "#!/bin/sh\n"
                     "case \"$*\" in *' 77 '*) echo 'RUNNING|None'; echo 'PENDING|Resources';;\n"
                     "*' 78 '*) echo 'slurm_load_jobs error: Invalid job id specified' >&2; exit 1;;\n"
                     "esac\n");
    ck_assert_int_eq(chmod(path, 0755), 0);
    const char *args[] = {"sweep", spec, "--out", dir, "--engine", "serial", NULL};
    /* a folder that once submitted job 78 (ended): dropped from jobids, the sweep runs */
    char sl[PATH_MAX + 64];
    snprintf(sl, sizeof sl, "%s/slurm", dir);
    ck_assert_int_eq(mkdir(dir, 0755), 0);
    ck_assert_msg(lcebeam(args, e, sizeof e) == 0, "%s", e); /* makes the folder */
    ck_assert_int_eq(mkdir(sl, 0755), 0);
    snprintf(path, sizeof path, "%s/slurm/jobids", dir);
    write_file(path, "78\t/x/list-1.txt\n77\t/x/list-2.txt\n");
    const char *old_path = getenv("PATH");
    char saved[8192], newp[8192 + 2 * PATH_MAX];
    snprintf(saved, sizeof saved, "%s", old_path ? old_path : "/usr/bin:/bin");
    snprintf(newp, sizeof newp, "%s:%s", fake, saved);
    setenv("PATH", newp, 1);
    /* job 77 still in the queue: refused, nothing run, job 77 named with its state */
    snprintf(path, sizeof path, "%s/points/0000/summary.tsv", dir);
    struct stat s0, s1;
    ck_assert_int_eq(stat(path, &s0), 0);
    int st = lcebeam(args, e, sizeof e);
    ck_assert_msg(st == 1, "exit %d: %s", st, e);
    ck_assert_msg(strstr(e, "Slurm job 77 of this sweep is still in the queue (1 running, 1 pending (Resources)); "
                            "nothing run or submitted"), "%s", e);
    ck_assert_msg(strstr(e, "--attach") && strstr(e, "scancel 77"), "%s", e);
    ck_assert_int_eq(stat(path, &s1), 0);
    ck_assert(s0.st_mtim.tv_nsec == s1.st_mtim.tv_nsec && s0.st_mtim.tv_sec == s1.st_mtim.tv_sec);
    snprintf(path, sizeof path, "%s/slurm/jobids", dir);
    size_t n;
    char *ids = read_all(path, &n);
    ck_assert_str_eq(ids, "77\t/x/list-2.txt\n"); /* 78 forgotten, 77 kept */
    free(ids);
    /* no squeue to ask: refused as well, saying why */
    setenv("PATH", "/nonexistent", 1);
    const char *sargs[] = {"sweep", spec, "--out", dir, "--engine", "serial", NULL};
    st = lcebeam(sargs, e, sizeof e);
    ck_assert_msg(st == 1 && strstr(e, "Slurm job 77 was submitted from this folder and squeue is not in PATH"), "%d %s",
                  st, e);
    setenv("PATH", saved, 1);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("sweep");
    TCase *tc = tcase_create("spec");
    tcase_add_test(tc, grid_and_values);
    tcase_add_test(tc, refusals);
    tcase_add_test(tc, points_validated);
    tcase_add_test(tc, scene_lookup);
    suite_add_tcase(s, tc);
    TCase *tb = tcase_create("binary");
    tcase_add_checked_fixture(tb, setup, teardown);
    tcase_set_timeout(tb, 120);
    tcase_add_test(tb, serial_resume_and_failure);
    tcase_add_test(tb, sigterm_interrupts_a_point);
    tcase_add_test(tb, interrupted_point_continues_bit_identical);
    tcase_add_test(tb, bytes_a_point_at_the_defaults);
    tcase_add_test(tb, slurm_tasks_balanced);
    tcase_add_test(tb, progress_counts_each_point_once);
    tcase_add_test(tb, live_slurm_job_blocks_a_second_sweep);
    suite_add_tcase(s, tb);
    return check_run(s);
}
