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
    ck_assert(exists(dir, "points/0001/history.tsv") && exists(dir, "points/0001/summary.tsv"));
    /* resume: complete points are kept (their files untouched), the failed ones rerun */
    struct stat s0, s1;
    snprintf(path, sizeof path, "%s/points/0000/summary.tsv", dir);
    stat(path, &s0);
    st = lcebeam(args, e, sizeof e);
    ck_assert_int_eq(st, 3);
    ck_assert_msg(strstr(e, "4 points, 2 to run"), "%s", e);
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
    suite_add_tcase(s, tb);
    return check_run(s);
}
