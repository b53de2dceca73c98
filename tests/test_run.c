/* test_run.c -- `lcebeam run` through the binary ($LCE_BIN, default bin/lcebeam): a
 * normal short run (exit 0, complete files, every SCENES.md key in the summary), SIGINT
 * during a long run (exit 130, partial history of complete rows, nothing under a
 * complete name), and a solver failure (exit 3, one stderr line naming t, the stage and
 * the residual, partial history kept). */
#include <check.h>
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "util_scene.h"

static char bin[PATH_MAX];
static char root[PATH_MAX];
static char tmp[PATH_MAX];

static void setup(void) { bin_setup(bin, root, tmp, "run"); }
static void teardown(void) { bin_teardown(tmp); }



/* Start the program (args NULL-terminated, without argv[0]) in the repository root with
 * stdout/stderr into files of the scratch directory.  Returns the pid. */
static pid_t spawn(const char *tag, const char *const *args)
{
    char po[PATH_MAX + 32], pe[PATH_MAX + 32];
    snprintf(po, sizeof po, "%s/%s.stdout", tmp, tag);
    snprintf(pe, sizeof pe, "%s/%s.stderr", tmp, tag);
    return bin_spawn(bin, root, args, po, pe);
}

static char *stderr_of(const char *tag, size_t *n)
{
    char pe[PATH_MAX + 32];
    snprintf(pe, sizeof pe, "%s/%s.stderr", tmp, tag);
    char *s = read_all(pe, n);
    ck_assert_ptr_nonnull(s);
    return s;
}

/* Check a table: header "# a\tb..." with ncol names, then rows of ncol numbers, each
 * ending in '\n'.  Returns the number of rows; t of the first and last row. */
static int check_table(const char *dir, const char *name, int ncol, double *t_first, double *t_last)
{
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    size_t n;
    char *buf = read_all(path, &n);
    ck_assert_msg(buf != NULL, "no %s", path);
    ck_assert_msg(n > 0 && buf[n - 1] == '\n', "%s: empty or last row incomplete", name);
    ck_assert_msg(strncmp(buf, "# ", 2) == 0, "%s: no header", name);
    int rows = -1;
    char *line = buf;
    while (*line) {
        char *end = strchr(line, '\n');
        ck_assert_ptr_nonnull(end);
        int fields = 1;
        for (char *q = line; q < end; q++) fields += *q == '\t';
        ck_assert_msg(fields == ncol, "%s line %d: %d fields, want %d", name, rows + 2, fields, ncol);
        if (rows >= 0) {
            char *q = line;
            for (int c = 0; c < ncol; c++) {
                char *e;
                double v = strtod(q, &e);
                ck_assert_msg(e != q, "%s line %d field %d not a number", name, rows + 2, c);
                if (c == 0) { if (rows == 0) *t_first = v; *t_last = v; }
                q = e;
            }
        }
        rows++;
        line = end + 1;
    }
    free(buf);
    return rows;
}

static void out_dir(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", tmp, name);
}

/* ---- a normal short run ------------------------------------------------------------- */

START_TEST(short_run_writes_complete_files)
{
    char dir[PATH_MAX + 16];
    out_dir(dir, sizeof dir, "ok");
    const char *args[] = {"run", "data/bend.scene", "--set", "t_end=1", "--set", "n_s=8", "--set", "n_z=4",
                          "--out", dir, NULL};
    int st = bin_wait(spawn("ok", args));
    size_t ne;
    char *err = stderr_of("ok", &ne);
    ck_assert_msg(st == 0, "exit %d: %s", st, err);
    free(err);
    ck_assert(exists(dir, "history.tsv") && exists(dir, "summary.tsv"));
    ck_assert(exists(dir, "shapes.tsv") && exists(dir, "profiles.tsv"));   /* dt_shape = 1 */
    ck_assert(!exists(dir, "history.partial.tsv") && !exists(dir, "summary.partial.tsv"));
    ck_assert(!exists(dir, "shapes.partial.tsv") && !exists(dir, "profiles.partial.tsv"));
    double t0 = -1, t1 = -1;
    int rows = check_table(dir, "history.tsv", 16, &t0, &t1);
    /* one row per dt_out = 0.05 from 0 to 1 */
    ck_assert_int_eq(rows, 21);
    ck_assert_double_eq(t0, 0.0);
    ck_assert_double_eq_tol(t1, 1.0, 1e-12);
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/history.tsv", dir);
    size_t n;
    char *h = read_all(path, &n);
    ck_assert_ptr_nonnull(h);
    ck_assert_msg(strncmp(h, "# t\ttip_x\ttip_y\tstress\tnc_avg\tT_max\tE_kin\tE_el", 46) == 0, "header: %.80s", h);
    /* physics of the last row: bent toward the light (tip_y > 0), n_c rising, T above T_env */
    char *last = h + n - 2;
    while (last > h && *last != '\n') last--;
    double v[16];
    char *q = last + 1;
    for (int c = 0; c < 16; c++) v[c] = strtod(q, &q);
    ck_assert_double_gt(v[2], 0.05 * 5e-3);
    ck_assert_double_gt(v[4], 0.0);
    ck_assert_double_gt(v[5], 296.0);
    free(h);
    /* summary: every SCENES.md key and the counters, as key<TAB>value lines */
    snprintf(path, sizeof path, "%s/summary.tsv", dir);
    char *s = read_all(path, &n);
    ck_assert_ptr_nonnull(s);
    static const char *const keys[] = {
        "L", "w", "h", "E", "rho", "tau", "Gamma", "d", "zeta", "C_th", "C_ch", "c_s", "k_a", "h_c",
        "T_env", "T_0", "U_minus_Delta", "J", "alpha", "lit_from", "lit_to", "pulse_on", "pulse_off",
        "bc", "effects", "decay", "inertia", "tip_angle0", "gravity", "damping", "t_end", "dt_out",
        "n_s", "n_z", "dt", "wall_s", "steps", "rejected_steps", "split_iters", "newton_iters"};
    for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
        char pat[64];
        snprintf(pat, sizeof pat, "\n%s\t", keys[k]);
        int at_start = strncmp(s, pat + 1, strlen(pat + 1)) == 0;
        ck_assert_msg(at_start || strstr(s, pat), "summary.tsv lacks key '%s'", keys[k]);
    }
    ck_assert_ptr_nonnull(strstr(s, "\nt_end\t1\n"));
    ck_assert_ptr_nonnull(strstr(s, "\nn_s\t8\n"));
    char *st_line = strstr(s, "\nsteps\t");
    ck_assert_ptr_nonnull(st_line);
    ck_assert_int_ge(atol(st_line + 7), 20);
    free(s);
}
END_TEST

/* ---- SIGINT --------------------------------------------------------------------------- */

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {}
}

START_TEST(sigint_keeps_partial_output_and_exits_130)
{
    char dir[PATH_MAX + 16];
    out_dir(dir, sizeof dir, "int");
    const char *args[] = {"run", "data/oscill.scene", "--out", dir, NULL};   /* ~10 s of work */
    pid_t pid = spawn("int", args);
    /* wait until it writes (the partial history appears), then a little more */
    for (int k = 0; k < 200 && !exists(dir, "history.partial.tsv"); k++) sleep_s(0.01);
    sleep_s(0.3);
    ck_assert_int_eq(kill(pid, SIGINT), 0);
    int st = bin_wait(pid);
    size_t ne;
    char *err = stderr_of("int", &ne);
    fprintf(stderr, "SIGINT: exit %d, stderr: %s", st, err);
    ck_assert_msg(st == 130, "exit %d, want 130: %s", st, err);
    ck_assert_ptr_nonnull(strstr(err, "interrupted at t = "));
    ck_assert_ptr_nonnull(strstr(err, "history.partial.tsv"));
    ck_assert(ne > 0 && err[ne - 1] == '\n' && memchr(err, '\n', ne - 1) == NULL);
    free(err);
    ck_assert(!exists(dir, "history.tsv"));
    ck_assert(!exists(dir, "summary.tsv"));
    ck_assert(!exists(dir, "shapes.tsv") && !exists(dir, "profiles.tsv"));
    double t0 = -1, t1 = -1;
    int rows = check_table(dir, "history.partial.tsv", 16, &t0, &t1);
    fprintf(stderr, "SIGINT: %d complete partial rows, t from %g to %g s\n", rows, t0, t1);
    ck_assert_int_ge(rows, 2);
    ck_assert_double_eq(t0, 0.0);
    ck_assert_double_gt(t1, 0.0);
    ck_assert_double_lt(t1, 10.0);
}
END_TEST

/* ---- solver failure ------------------------------------------------------------------- */

START_TEST(solver_failure_exits_3_with_one_line)
{
    char dir[PATH_MAX + 16];
    out_dir(dir, sizeof dir, "fail");
    const char *args[] = {"run", "data/bend.scene", "--set", "split_max=1", "--set", "split_tol=1e-15",
                          "--set", "dt_min=1e-6", "--set", "n_s=8", "--set", "n_z=4", "--out", dir, NULL};
    int st = bin_wait(spawn("fail", args));
    size_t ne;
    char *err = stderr_of("fail", &ne);
    fprintf(stderr, "solver failure: exit %d, stderr: %s", st, err);
    ck_assert_msg(st == 3, "exit %d, want 3: %s", st, err);
    ck_assert_msg(ne > 0 && err[ne - 1] == '\n' && memchr(err, '\n', ne - 1) == NULL, "not one line: [%s]", err);
    /* names t, the stage and the residual */
    char *pt = strstr(err, "t = ");
    ck_assert_ptr_nonnull(pt);
    double t = strtod(pt + 4, NULL);
    ck_assert_double_gt(t, 0.0);
    ck_assert_double_lt(t, 2e-6);   /* the last try: the smallest halved dt >= dt_min */
    ck_assert_ptr_nonnull(strstr(err, "split iteration"));
    char *pr = strstr(err, "residual ");
    ck_assert_ptr_nonnull(pr);
    char *e;
    double res = strtod(pr + 9, &e);
    ck_assert_ptr_ne(e, pr + 9);
    ck_assert_double_gt(res, 1e-15);
    free(err);
    ck_assert(exists(dir, "history.partial.tsv"));
    ck_assert(!exists(dir, "history.tsv") && !exists(dir, "summary.tsv"));
    double t0 = -1, t1 = -1;
    ck_assert_int_eq(check_table(dir, "history.partial.tsv", 16, &t0, &t1), 1);
    ck_assert_double_eq(t0, 0.0);
    /* the partial summary records the failure */
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/summary.partial.tsv", dir);
    size_t n;
    char *s = read_all(path, &n);
    ck_assert_msg(s != NULL, "no summary.partial.tsv");
    ck_assert_ptr_nonnull(strstr(s, "fail_stage\tsplit iteration\n"));
    free(s);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("run");
    TCase *tc = tcase_create("run");
    tcase_add_unchecked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, short_run_writes_complete_files);
    tcase_add_test(tc, sigint_keeps_partial_output_and_exits_130);
    tcase_add_test(tc, solver_failure_exits_3_with_one_line);
    suite_add_tcase(su, tc);
    SRunner *sr = srunner_create(su);
    srunner_run_all(sr, CK_NORMAL);
    int nf = srunner_ntests_failed(sr);
    srunner_free(sr);
    return nf ? EXIT_FAILURE : EXIT_SUCCESS;
}
