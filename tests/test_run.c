/* test_run.c -- `lcebeam run` through the binary ($LCE_BIN, default bin/lcebeam): a
 * normal short run (exit 0, complete files, every scene key in the summary), SIGINT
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

#include "util_check.h"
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

/* Check a table: line 1 "# a\tb..." with ncol names, line 2 "# run_id\t<id>" (into id,
 * may be NULL), then rows of ncol numbers, each ending in '\n'.  Returns the number of
 * rows; t of the first and last row. */
/* killed: a process killed outright (SIGKILL) may leave the write it was in cut short by
 * the kernel: an unterminated last line (docs/output.md), which a reader does not take
 * as a row.  It must then be the start of a row (number characters and tabs), and is
 * left out; every terminated line must still be a whole row. */
static int check_table_x(const char *dir, const char *name, int ncol, double *t_first, double *t_last,
                         char *id, size_t idlen, int killed)
{
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    size_t n;
    char *buf = read_all(path, &n);
    ck_assert_msg(buf != NULL, "no %s", path);
    if (killed && n > 0 && buf[n - 1] != '\n') {
        size_t cut = n;
        while (cut > 0 && buf[cut - 1] != '\n') cut--;
        for (size_t i = cut; i < n; i++)
            ck_assert_msg(strchr("0123456789.eE+-natif\t", buf[i]) != NULL, "%s: torn tail holds 0x%02x", name,
                          (unsigned char)buf[i]);
        fprintf(stderr, "%s: the killed write left an unterminated last line of %zu bytes (not a row)\n", name,
                n - cut);
        buf[cut] = '\0';
        n = cut;
    }
    ck_assert_msg(n > 0 && buf[n - 1] == '\n', "%s: empty or last row incomplete", name);
    ck_assert_msg(strncmp(buf, "# ", 2) == 0, "%s: no header", name);
    char *l2 = strchr(buf, '\n') + 1;
    ck_assert_msg(strncmp(l2, "# run_id\t", 9) == 0, "%s: line 2 is not the run id", name);
    if (id) snprintf(id, idlen, "%.*s", (int)strcspn(l2 + 9, "\n"), l2 + 9);
    int rows = -1;
    char *line = buf;
    while (*line) {
        char *end = strchr(line, '\n');
        ck_assert_ptr_nonnull(end);
        if (line == l2) { line = end + 1; continue; }
        int fields = 1;
        for (char *q = line; q < end; q++) fields += *q == '\t';
        ck_assert_msg(fields == ncol, "%s line %d: %d fields, want %d", name, rows + 3, fields, ncol);
        if (rows >= 0) {
            char *q = line;
            for (int c = 0; c < ncol; c++) {
                char *e;
                double v = strtod(q, &e);
                ck_assert_msg(e != q, "%s line %d field %d not a number", name, rows + 3, c);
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

static int check_table_id(const char *dir, const char *name, int ncol, double *t_first, double *t_last,
                          char *id, size_t idlen)
{
    return check_table_x(dir, name, ncol, t_first, t_last, id, idlen, 0);
}

static int check_table(const char *dir, const char *name, int ncol, double *t_first, double *t_last)
{
    return check_table_id(dir, name, ncol, t_first, t_last, NULL, 0);
}

/* The value of key in DIR/NAME (a summary), into v; 0 if absent. */
static int summary_value(const char *dir, const char *name, const char *key, char *v, size_t len)
{
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    size_t n;
    char *s = read_all(path, &n);
    if (!s) return 0;
    char pat[128];
    snprintf(pat, sizeof pat, "\n%s\t", key);
    char *hit = strncmp(s, pat + 1, strlen(pat + 1)) == 0 ? s - 1 : strstr(s, pat);
    if (hit) snprintf(v, len, "%.*s", (int)strcspn(hit + strlen(pat), "\n"), hit + strlen(pat));
    free(s);
    return hit != NULL;
}

static void out_dir(char *buf, size_t len, const char *name)
{
    if ((size_t)snprintf(buf, len, "%s/%s", tmp, name) >= len) ck_abort_msg("path too long");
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
    char id[64], sid[64], val[256];
    int rows = check_table_id(dir, "history.tsv", HIST_NCOL, &t0, &t1, id, sizeof id);
    /* every file names the run; the summary says what ran, where, when, which build */
    ck_assert(summary_value(dir, "summary.tsv", "run_id", sid, sizeof sid));
    ck_assert_str_eq(id, sid);
    check_table_id(dir, "shapes.tsv", 5, &t0, &t1, sid, sizeof sid);
    ck_assert_str_eq(id, sid);
    static const char *const prov[] = {"program", "version", "build", "command", "cwd", "host", "start_utc", "files"};
    for (size_t k = 0; k < sizeof prov / sizeof *prov; k++)
        ck_assert_msg(summary_value(dir, "summary.tsv", prov[k], val, sizeof val) && val[0], "summary.tsv lacks %s", prov[k]);
    summary_value(dir, "summary.tsv", "start_utc", val, sizeof val);
    ck_assert_msg(strlen(val) == 20 && val[4] == '-' && val[10] == 'T' && val[19] == 'Z', "start_utc %s", val);
    summary_value(dir, "summary.tsv", "command", val, sizeof val);
    ck_assert_msg(strstr(val, " run data/bend.scene --set t_end=1 ") != NULL, "command %s", val);
    t0 = -1;
    rows = check_table(dir, "history.tsv", HIST_NCOL, &t0, &t1);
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
    /* summary: every scene key and the counters, as key<TAB>value lines */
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
    ck_assert_ptr_nonnull(strstr(err, "lcebeam: interrupted (SIGINT) at t = "));
    ck_assert_ptr_nonnull(strstr(err, "history.partial.tsv"));
    ck_assert(ne > 0 && err[ne - 1] == '\n' && memchr(err, '\n', ne - 1) == NULL);
    free(err);
    ck_assert(!exists(dir, "history.tsv"));
    ck_assert(!exists(dir, "summary.tsv"));
    ck_assert(!exists(dir, "shapes.tsv") && !exists(dir, "profiles.tsv"));
    double t0 = -1, t1 = -1;
    int rows = check_table(dir, "history.partial.tsv", HIST_NCOL, &t0, &t1);
    fprintf(stderr, "SIGINT: %d complete partial rows, t from %g to %g s\n", rows, t0, t1);
    char v[64];
    ck_assert(summary_value(dir, "summary.partial.tsv", "status", v, sizeof v));
    ck_assert_str_eq(v, "interrupted");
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
    ck_assert_int_eq(check_table(dir, "history.partial.tsv", HIST_NCOL, &t0, &t1), 1);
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

/* ---- two runs, one folder ------------------------------------------------------------ */

/* A delay uniform in [lo, hi] s, different at every call (printed by the callers, so a
 * failure says when the signal came). */
static double random_delay(double lo, double hi)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    unsigned seed = (unsigned)ts.tv_nsec ^ (unsigned)getpid();
    return lo + (hi - lo) * (double)(rand_r(&seed) % 10007) / 10006.0;
}

/* Start a long run (oscill) into dir and return once it holds the folder (its partial
 * history has appeared). */
static pid_t start_long(const char *tag, const char *dir, int force)
{
    const char *args[] = {"run", "data/oscill.scene", "--out", dir, force ? "--force" : NULL, NULL};
    pid_t pid = spawn(tag, args);
    for (int k = 0; k < 500 && !exists(dir, "history.partial.tsv"); k++) sleep_s(0.005);
    ck_assert_msg(exists(dir, "history.partial.tsv"), "%s: no partial history after 2.5 s", tag);
    return pid;
}

START_TEST(second_run_into_a_busy_folder_is_refused)
{
    char dir[PATH_MAX + 16];
    out_dir(dir, sizeof dir, "busy");
    pid_t a = start_long("busyA", dir, 0);
    const char *args[] = {"run", "data/bend.scene", "--set", "t_end=1", "--out", dir, "--force", NULL};
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int st = bin_wait(spawn("busyB", args));
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double wait = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    size_t ne;
    char *err = stderr_of("busyB", &ne);
    fprintf(stderr, "busy folder: exit %d after %.3f s: %s", st, wait, err);
    ck_assert_msg(st == 75, "second run: exit %d, want 75: %s", st, err);
    ck_assert(ne > 0 && err[ne - 1] == '\n' && memchr(err, '\n', ne - 1) == NULL);
    char pid[32];
    snprintf(pid, sizeof pid, "pid %ld", (long)a);
    ck_assert_msg(strncmp(err, "lcebeam: ", 9) == 0 && strstr(err, dir) && strstr(err, pid), "%s", err);
    free(err);
    /* the first run is undisturbed: it completes, and the folder holds it alone */
    int sa = bin_wait(a);
    err = stderr_of("busyA", &ne);
    ck_assert_msg(sa == 0, "first run: exit %d: %s", sa, err);
    free(err);
    double tf, tl;
    char id[64], sid[64];
    int rows = check_table_id(dir, "history.tsv", HIST_NCOL, &tf, &tl, id, sizeof id);
    ck_assert_int_eq(rows, 10001);
    ck_assert_double_eq_tol(tl, 10.0, 1e-9);
    summary_value(dir, "summary.tsv", "run_id", sid, sizeof sid);
    ck_assert_str_eq(id, sid);
    summary_value(dir, "summary.tsv", "t_end", sid, sizeof sid);
    ck_assert_str_eq(sid, "10");
    ck_assert(!exists(dir, "history.partial.tsv") && !exists(dir, "summary.partial.tsv"));
}
END_TEST

/* ---- a killed re-run leaves the complete run alone --------------------------------------- */

static char *slurp(const char *dir, const char *name, size_t *n)
{
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return read_all(path, n);
}

START_TEST(killed_rerun_keeps_the_complete_run)
{
    char dir[PATH_MAX + 16];
    out_dir(dir, sizeof dir, "kill");
    const char *first[] = {"run", "data/oscill.scene", "--set", "t_end=0.2", "--set", "dt_shape=0.1",
                           "--out", dir, NULL};
    ck_assert_int_eq(bin_wait(spawn("kill1", first)), 0);
    static const char *const FILES[] = {"history.tsv", "shapes.tsv", "profiles.tsv", "summary.tsv"};
    char *before[4];
    size_t nb[4];
    for (int i = 0; i < 4; i++) ck_assert_ptr_nonnull(before[i] = slurp(dir, FILES[i], &nb[i]));
    /* without --force the complete run is refused, and nothing changes */
    const char *again[] = {"run", "data/oscill.scene", "--out", dir, NULL};
    int st = bin_wait(spawn("kill2", again));
    size_t ne;
    char *err = stderr_of("kill2", &ne);
    ck_assert_msg(st == 1 && strstr(err, "holds a complete run") && strstr(err, "--force"), "exit %d: %s", st, err);
    free(err);
    /* with --force, killed at a random moment of its run */
    double delay = random_delay(0.02, 0.4);
    pid_t b = start_long("kill3", dir, 1);
    sleep_s(delay);
    ck_assert_int_eq(kill(b, SIGKILL), 0);
    ck_assert_int_eq(bin_wait(b), 128 + SIGKILL);
    for (int i = 0; i < 4; i++) {
        size_t n;
        char *now = slurp(dir, FILES[i], &n);
        ck_assert_msg(now && n == nb[i] && memcmp(now, before[i], n) == 0, "%s changed by a killed run", FILES[i]);
        free(now);
        free(before[i]);
    }
    /* the killed run's partial rows are whole and name it, not the complete run */
    double tf, tl;
    char id_old[64], id_new[64];
    summary_value(dir, "summary.tsv", "run_id", id_old, sizeof id_old);
    int rows = check_table_x(dir, "history.partial.tsv", HIST_NCOL, &tf, &tl, id_new, sizeof id_new, 1);
    fprintf(stderr, "SIGKILL after %.3f s: %d whole partial rows to t = %g; complete run %s kept, killed run %s\n",
            delay, rows, tl, id_old, id_new);
    ck_assert_str_ne(id_old, id_new);
}
END_TEST

/* ---- SIGTERM and SIGHUP end a run as SIGINT does ------------------------------------------ */

static void end_by_signal(int sig, const char *name, double max_delay)
{
    char dir[PATH_MAX + 64], tag[16];
    snprintf(tag, sizeof tag, "sig%d", sig & 255);
    out_dir(dir, sizeof dir, tag);
    double delay = random_delay(0.0, max_delay);
    pid_t pid = start_long(tag, dir, 0);
    sleep_s(delay);
    ck_assert_int_eq(kill(pid, sig), 0);
    int st = bin_wait(pid);
    size_t ne;
    char *err = stderr_of(tag, &ne);
    fprintf(stderr, "%s after %.3f s: exit %d, %s", name, delay, st, err);
    ck_assert_msg(st == 128 + sig, "%s: exit %d, want %d: %s", name, st, 128 + sig, err);
    char want[64];
    snprintf(want, sizeof want, "lcebeam: interrupted (%s) at t = ", name);
    ck_assert_msg(strncmp(err, want, strlen(want)) == 0, "%s", err);
    ck_assert(err[ne - 1] == '\n' && memchr(err, '\n', ne - 1) == NULL);
    double t_said = strtod(err + strlen(want), NULL);
    free(err);
    ck_assert(!exists(dir, "history.tsv") && !exists(dir, "summary.tsv"));
    double tf, tl;
    char id[64], sid[64], v[64];
    int rows = check_table_id(dir, "history.partial.tsv", HIST_NCOL, &tf, &tl, id, sizeof id);
    ck_assert_int_ge(rows, 1);
    ck_assert(summary_value(dir, "summary.partial.tsv", "run_id", sid, sizeof sid));
    ck_assert_str_eq(id, sid);
    ck_assert(summary_value(dir, "summary.partial.tsv", "status", v, sizeof v));
    ck_assert_str_eq(v, "interrupted");
    ck_assert(summary_value(dir, "summary.partial.tsv", "t_reached", v, sizeof v));
    double t_reached = strtod(v, NULL);
    fprintf(stderr, "%s: %d whole rows to t = %g, t_reached %g\n", name, rows, tl, t_reached);
    ck_assert_double_eq_tol(t_reached, t_said, 1e-5 * (1 + t_said));
    ck_assert(t_reached >= tl && t_reached < tl + 1e-3 + 1e-9);   /* dt_out = 1e-3 */
}

START_TEST(sigterm_at_a_random_time)
{
    end_by_signal(SIGTERM, "SIGTERM", 0.4);
}
END_TEST

START_TEST(sighup_ends_a_run)
{
    end_by_signal(SIGHUP, "SIGHUP", 0.05);
}
END_TEST

/* ---- the folder of a run without --out -------------------------------------------------- */

START_TEST(default_folder_names_the_settings)
{
    char scene[PATH_MAX + 32], cwd[PATH_MAX + 16];
    snprintf(scene, sizeof scene, "%s/data/bend.scene", root);
    snprintf(cwd, sizeof cwd, "%s/dflt", tmp);
    ck_assert_int_eq(mkdir(cwd, 0755), 0);
    const char *as_is[] = {"run", scene, "--set", "t_end=30", NULL};           /* the scene's own t_end */
    const char *a[] = {"run", scene, "--set", "t_end=0.5", "--set", "J=2e3", NULL};
    const char *b[] = {"run", scene, "--set", "J=2000", "--set", "t_end=0.5", NULL};  /* the same settings */
    char po[PATH_MAX + 64], pe[PATH_MAX + 64];
    snprintf(po, sizeof po, "%s/dflt.out", tmp);
    snprintf(pe, sizeof pe, "%s/dflt.err", tmp);
    ck_assert_int_eq(bin_wait(bin_spawn(bin, cwd, as_is, po, pe)), 0);
    ck_assert(exists(cwd, "out/bend/summary.tsv"));
    ck_assert_int_eq(bin_wait(bin_spawn(bin, cwd, a, po, pe)), 0);
    size_t n;
    char *e = read_all(pe, &n);
    char *at = strstr(e, "output in out/bend-");
    ck_assert_msg(at != NULL, "%s", e);
    char name[64];
    snprintf(name, sizeof name, "%.17s/summary.tsv", at + 10);
    fprintf(stderr, "default folder: %s", e);
    free(e);
    ck_assert_msg(exists(cwd, name), "no %s", name);
    ck_assert_int_eq(bin_wait(bin_spawn(bin, cwd, b, po, pe)), 1);   /* same folder: complete, refused */
    e = read_all(pe, &n);
    ck_assert_msg(strstr(e, "holds a complete run") && strstr(e, "out/bend-"), "%s", e);
    free(e);
}
END_TEST

/* ---- warnings reach the summary ------------------------------------------------------------ */

START_TEST(warnings_in_the_summary)
{
    char dir[PATH_MAX + 16], v[512];
    out_dir(dir, sizeof dir, "warn");
    const char *args[] = {"run", "data/bend.scene", "--set", "t_end=0.1", "--set", "T_env=25", "--set", "T_0=25",
                          "--out", dir, NULL};
    ck_assert_int_eq(bin_wait(spawn("warn", args)), 0);
    size_t ne;
    char *err = stderr_of("warn", &ne);
    ck_assert_msg(strncmp(err, "lcebeam: warning: T_env = 25 K", 30) == 0, "%s", err);
    free(err);
    ck_assert(summary_value(dir, "summary.tsv", "warnings", v, sizeof v));
    ck_assert_msg(strstr(v, "T_env = 25 K is below 150 K: kelvin?") && strstr(v, " | T_0 = 25 K"), "%s", v);
}
END_TEST

/* ---- continue = uninterrupted ------------------------------------------------------- */

/* DIR/NAME and REF/NAME the same but for line 2 (the run id): the same rows, bit for bit. */
static void same_table(const char *a, const char *b, const char *name)
{
    size_t na, nb;
    char *x = slurp(a, name, &na), *y = slurp(b, name, &nb);
    ck_assert_msg(x && y, "%s missing in %s or %s", name, a, b);
    char *x2 = strchr(strchr(x, '\n') + 1, '\n') + 1, *y2 = strchr(strchr(y, '\n') + 1, '\n') + 1;
    size_t lx = na - (size_t)(x2 - x), ly = nb - (size_t)(y2 - y);
    size_t at = 0;
    while (at < lx && at < ly && x2[at] == y2[at]) at++;
    ck_assert_msg(lx == ly && at == lx, "%s: %s and %s differ at byte %zu of the rows (%zu, %zu bytes)", name, a, b,
                  at, lx, ly);
    free(x);
    free(y);
}

/* The summaries agree on every key but the run's own (provenance, wall time). */
static void same_counters(const char *a, const char *b)
{
    static const char *const KEYS[] = {"t_reached", "steps", "rejected_steps", "split_iters", "rod_calls",
                                       "newton_iters", "band_factorizations", "heat_factorizations", "status",
                                       "osc_state", "osc_freq_Hz", "osc_amp_m", "osc_cycles", "osc_window_rows",
                                       "osc_W_light_cycle_J"};
    for (size_t k = 0; k < sizeof KEYS / sizeof *KEYS; k++) {
        char va[128] = "", vb[128] = "";
        int ha = summary_value(a, "summary.tsv", KEYS[k], va, sizeof va);
        int hb = summary_value(b, "summary.tsv", KEYS[k], vb, sizeof vb);
        ck_assert_msg(ha == hb && !strcmp(va, vb), "%s: %s in %s, %s in %s", KEYS[k], va, a, vb, b);
    }
}

static int run_args(const char *tag, const char *const *args)
{
    int st = bin_wait(spawn(tag, args));
    size_t ne;
    char *err = stderr_of(tag, &ne);
    if (st != 0) fprintf(stderr, "%s: exit %d: %s", tag, st, err);
    free(err);
    return st;
}

/* A run to t1 continued to t2 equals a run straight to t2, for each scene. */
START_TEST(continue_equals_uninterrupted)
{
    static const struct { const char *scene, *t1, *t2; int shapes; const char *kv; } C[] = {
        {"oscill", "t_end=0.9", "t_end=1", 1, NULL}, /* metrics window [0.8, 1]: its first rows read back */
        {"bend", "t_end=3", "t_end=6", 1, NULL},
        {"photostress", "t_end=3", "t_end=6.5", 0, NULL},
        /* the quasi-static step ceiling that follows the kinetics (tol lowers dt at this J):
         * its current value comes back from the checkpoint */
        {"bend", "t_end=1.5", "t_end=3", 0, "J=4e4"}};
    for (size_t i = 0; i < sizeof C / sizeof *C; i++) {
        char scene[64], a[PATH_MAX + 32], b[PATH_MAX + 32];
        snprintf(scene, sizeof scene, "data/%s.scene", C[i].scene);
        snprintf(a, sizeof a, "%s/cont_%s%zu", tmp, C[i].scene, i);
        snprintf(b, sizeof b, "%s/ref_%s%zu", tmp, C[i].scene, i);
        const char *kv = C[i].kv ? C[i].kv : C[i].t1;   /* a repeated key: the last one holds */
        ck_assert_int_eq(run_args("c1", (const char *[]){"run", scene, "--set", kv, "--set", C[i].t1, "--out", a, NULL}), 0);
        ck_assert(exists(a, "checkpoint.bin"));
        ck_assert_int_eq(run_args("c2", (const char *[]){"run", "--continue", a, "--set", C[i].t2, NULL}), 0);
        kv = C[i].kv ? C[i].kv : C[i].t2;
        ck_assert_int_eq(run_args("c3", (const char *[]){"run", scene, "--set", kv, "--set", C[i].t2, "--out", b, NULL}), 0);
        same_table(a, b, "history.tsv");
        if (C[i].shapes) { same_table(a, b, "shapes.tsv"); same_table(a, b, "profiles.tsv"); }
        same_counters(a, b);
        char v[64];
        ck_assert(summary_value(a, "summary.tsv", "continued_from", v, sizeof v));
        fprintf(stderr, "continue %s %s: %s then %s = %s straight, bit for bit\n", C[i].scene, C[i].kv ? C[i].kv : "",
                C[i].t1, C[i].t2, C[i].t2);
    }
}
END_TEST

/* Interrupted by SIGTERM, or killed with SIGKILL (continued from the last periodic
 * checkpoint), at a random moment: continued, the same as never stopped. */
static void stopped_then_continued(int sig, const char *name)
{
    char a[PATH_MAX + 32], b[PATH_MAX + 32];
    snprintf(a, sizeof a, "%s/stop%d", tmp, sig);
    snprintf(b, sizeof b, "%s/stopref%d", tmp, sig);
    const char *args[] = {"run", "data/oscill.scene", "--set", "t_end=2", "--checkpoint-every", "0", "--out", a, NULL};
    double delay = random_delay(0.02, 0.2);
    pid_t pid = spawn("stop", args);
    for (int k = 0; k < 500 && !exists(a, "history.partial.tsv"); k++) sleep_s(0.005);
    sleep_s(delay);
    kill(pid, sig);
    int st = bin_wait(pid);
    double t0 = 0;
    char v[64];
    if (summary_value(a, "summary.partial.tsv", "t_reached", v, sizeof v)) t0 = strtod(v, NULL);
    fprintf(stderr, "%s after %.3f s: exit %d (t reached %g)\n", name, delay, st, t0);
    const char *cont[] = {"run", "--continue", a, NULL};
    ck_assert_int_eq(run_args("cont", cont), 0);
    ck_assert_int_eq(run_args("stopref", (const char *[]){"run", "data/oscill.scene", "--set", "t_end=2", "--out", b, NULL}), 0);
    same_table(a, b, "history.tsv");
    same_table(a, b, "shapes.tsv");
    same_counters(a, b);
}

START_TEST(sigterm_then_continue) { stopped_then_continued(SIGTERM, "SIGTERM"); }
END_TEST

START_TEST(sigkill_then_continue) { stopped_then_continued(SIGKILL, "SIGKILL"); }
END_TEST

/* What --continue refuses, each with one line and status 2. */
START_TEST(continue_refusals)
{
    char a[PATH_MAX + 32], e[PATH_MAX + 32];
    snprintf(a, sizeof a, "%s/refuse", tmp);
    snprintf(e, sizeof e, "%s/empty", tmp);
    ck_assert_int_eq(mkdir(e, 0755), 0);
    ck_assert_int_eq(run_args("r0", (const char *[]){"run", "data/bend.scene", "--set", "t_end=1", "--out", a, NULL}), 0);
    static const struct { const char *args[8]; const char *want; } C[] = {
        {{"run", "--continue", NULL, "--set", "J=800", NULL}, "key 'J' is 400 in the run in"},
        {{"run", "--continue", NULL, "--set", "n_s=12", NULL}, "key 'n_s'"},
        {{"run", "--continue", NULL, NULL}, "is not beyond t = 1"},
        {{"run", "--continue", NULL, "--set", "t_end=2", "--bogus", NULL}, "unknown or incomplete argument"},
        {{"run", "--continue", "EMPTY", NULL}, "holds no checkpoint"},
    };
    for (size_t i = 0; i < sizeof C / sizeof *C; i++) {
        const char *args[8];
        for (int k = 0; k < 8; k++) args[k] = C[i].args[k];
        args[2] = args[2] ? e : a;
        pid_t pid = spawn("refuse", args);
        int st = bin_wait(pid);
        size_t ne;
        char *err = stderr_of("refuse", &ne);
        ck_assert_msg(st == 2 && !strncmp(err, "lcebeam: ", 9) && strstr(err, C[i].want) && memchr(err, '\n', ne - 1) == NULL,
                      "case %zu: exit %d: %s", i, st, err);
        free(err);
    }
    /* a corrupt checkpoint: refused, the run in the folder untouched */
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/checkpoint.bin", a);
    FILE *f = fopen(path, "r+b");
    ck_assert_ptr_nonnull(f);
    fseek(f, 200, SEEK_SET);
    int c = fgetc(f);
    fseek(f, 200, SEEK_SET);
    fputc(c ^ 0x40, f);
    fclose(f);
    int st = bin_wait(spawn("corrupt", (const char *[]){"run", "--continue", a, "--set", "t_end=2", NULL}));
    size_t ne;
    char *err = stderr_of("corrupt", &ne);
    ck_assert_msg(st == 2 && strstr(err, "checksum"), "exit %d: %s", st, err);
    free(err);
    ck_assert(exists(a, "summary.tsv") && !exists(a, "history.partial.tsv"));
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
    tcase_add_test(tc, second_run_into_a_busy_folder_is_refused);
    tcase_add_test(tc, killed_rerun_keeps_the_complete_run);
    tcase_add_test(tc, sigterm_at_a_random_time);
    tcase_add_test(tc, sighup_ends_a_run);
    tcase_add_test(tc, default_folder_names_the_settings);
    tcase_add_test(tc, warnings_in_the_summary);
    tcase_add_test(tc, continue_equals_uninterrupted);
    tcase_add_test(tc, sigterm_then_continue);
    tcase_add_test(tc, sigkill_then_continue);
    tcase_add_test(tc, continue_refusals);
    suite_add_tcase(su, tc);
    return check_run(su);
}
