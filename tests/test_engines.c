/* test_engines.c -- the three sweep engines give the same sweep.tsv, bit for bit, in
 * every column but wall_s, cpu_s, host and run_id: a 6-point sweep of short oscill runs through
 * --engine serial, --engine parallel --jobs 2 (GNU parallel) and --engine slurm --wait
 * on a real single-node Slurm that tests/slurm-cluster.sh starts here (root, Debian
 * packages slurm-wlm and munge; `make test` installs them) and stops by pid afterwards.
 * On that Slurm also: a second sweep while the job runs submits and runs nothing,
 * --attach follows the job, the job id comes before any point completes, Ctrl-C cancels
 * the job and leaves none of it queued, and the interrupted point continues from its
 * checkpoint.  Under CI (CI set) a Slurm that cannot start is a failure, not a skip. */
#include <check.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "util_check.h"
#include "util_scene.h"

static char bin[PATH_MAX], root[PATH_MAX], tmp[PATH_MAX];
static int cluster_up = 0;
static char cluster[PATH_MAX + 32];

static void setup(void) { bin_setup(bin, root, tmp, "engines"); }
static void teardown(void) { bin_teardown(tmp); }

/* The test Slurm, once for the tcase that uses it, in Check's parent process (an unchecked
 * fixture): its teardown runs even when a check fails, which ends the test's own process
 * without its teardown, so the daemons are always stopped (by their pids). */
static int cluster_status = -1;   /* exit status of slurm-cluster.sh start */
static char croot[PATH_MAX];

static void cluster_setup(void)
{
    if (!getcwd(croot, sizeof croot)) return;
    /* its folder straight in /tmp: munged wants every folder above its socket
     * searchable by all */
    snprintf(cluster, sizeof cluster, "/tmp/lce_slurm.XXXXXX");
    if (!mkdtemp(cluster)) return;
    char cmd[4 * PATH_MAX];
    snprintf(cmd, sizeof cmd, "'%s/tests/slurm-cluster.sh' start '%s' > '%s/started'", croot, cluster, cluster);
    cluster_status = system(cmd);
    cluster_up = 1; /* stop whatever started */
}

static void cluster_teardown(void)
{
    if (!cluster_up) return;
    char cmd[4 * PATH_MAX];
    snprintf(cmd, sizeof cmd, "'%s/tests/slurm-cluster.sh' stop '%s'", croot, cluster);
    if (system(cmd) != 0) fprintf(stderr, "slurm-cluster stop failed\n");
    bin_teardown(cluster);
    cluster_up = 0;
}

static const char SPEC[] = "# 6 short oscill runs: an intensity axis and a damping axis\n"
                           "scene = oscill\nt_end = 0.3\ndt_shape = 0\n"
                           "J = 5e3, 1e4, 2e4\ndamping = 0, 0.5\n";

/* Start lcebeam sweep tmp/NAME.sweep (the text spec) --out tmp/NAME with extra args;
 * its pid (stderr into tmp/NAME.err). */
static pid_t sweep_start(const char *name, const char *spec_text, const char *const *extra)
{
    char spec[PATH_MAX + 32], out[PATH_MAX + 32], po[PATH_MAX + 32], pe[PATH_MAX + 32];
    snprintf(spec, sizeof spec, "%s/%s.sweep", tmp, name);
    snprintf(out, sizeof out, "%s/%s", tmp, name);
    snprintf(po, sizeof po, "%s/%s.out", tmp, name);
    snprintf(pe, sizeof pe, "%s/%s.err", tmp, name);
    FILE *f = fopen(spec, "w");
    ck_assert_ptr_nonnull(f);
    fputs(spec_text, f);
    fclose(f);
    const char *args[16] = {"sweep", spec, "--out", out};
    int a = 4;
    for (int k = 0; extra[k]; k++) args[a++] = extra[k];
    args[a] = NULL;
    return bin_spawn(bin, root, args, po, pe);
}

static void err_of(const char *name, char *e, size_t len)
{
    char pe[PATH_MAX + 32];
    snprintf(pe, sizeof pe, "%s/%s.err", tmp, name);
    size_t n;
    char *t = read_all(pe, &n);
    snprintf(e, len, "%s", t ? t : "");
    free(t);
}

/* The sweep of SPEC_TEXT into tmp/NAME to its end: exit status, stderr into e. */
static int sweep_spec(const char *name, const char *spec_text, const char *const *extra, char *e, size_t len)
{
    int st = bin_wait(sweep_start(name, spec_text, extra));
    err_of(name, e, len);
    return st;
}

static int sweep(const char *name, const char *const *extra, char *e, size_t len)
{
    return sweep_spec(name, SPEC, extra, e, len);
}

/* sweep.tsv of tmp/NAME without the columns wall_s, cpu_s, host and run_id. */
static char *table(const char *name)
{
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s/sweep.tsv", tmp, name);
    size_t n;
    char *t = read_all(path, &n);
    ck_assert_msg(t != NULL, "no %s", path);
    char *out = malloc(n + 1);
    ck_assert_ptr_nonnull(out);
    /* column numbers of the dropped names, from the header */
    int drop[64] = {0}, col = 0;
    const char *h = t + 2;
    for (const char *c = h;; c++)
        if (*c == '\t' || *c == '\n') {
            size_t l = (size_t)(c - h);
            if ((l == 6 && !strncmp(h, "wall_s", 6)) || (l == 5 && !strncmp(h, "cpu_s", 5)) ||
                (l == 4 && !strncmp(h, "host", 4)) ||
                (l == 6 && !strncmp(h, "run_id", 6)))
                drop[col] = 1;
            col++;
            h = c + 1;
            if (*c == '\n' || col >= 64) break;
        }
    /* rebuild each line from the kept fields */
    size_t o = 0;
    int first = 1;
    col = 0;
    const char *f0 = t;
    for (const char *c = t; *c; c++) {
        if (*c != '\t' && *c != '\n') continue;
        if (!drop[col]) {
            if (!first) out[o++] = '\t';
            memcpy(out + o, f0, (size_t)(c - f0));
            o += (size_t)(c - f0);
            first = 0;
        }
        col++;
        f0 = c + 1;
        if (*c == '\n') { out[o++] = '\n'; col = 0; first = 1; }
    }
    out[o] = '\0';
    free(t);
    return out;
}

static void same(const char *a, const char *b)
{
    char *x = table(a), *y = table(b);
    if (strcmp(x, y)) fprintf(stderr, "--- %s\n%s--- %s\n%s", a, x, b, y);
    ck_assert_msg(!strcmp(x, y), "sweep.tsv of %s and %s differ", a, b);
    /* all 6 points complete, and the table is not empty of numbers */
    int rows = 0;
    for (const char *c = x; (c = strstr(c, "\tcomplete\t")); c++) rows++;
    ck_assert_int_eq(rows, 6);
    free(x);
    free(y);
}

/* ---- interrupted points: whole rows, a partial summary, rerun on resume ------------------ */

static const char SPEC_LONG[] = "# points long enough to be interrupted\n"
                                "scene = oscill\nkeep = history\nt_end = 3\ndt_shape = 0\nJ = 5e3, 1e4, 2e4, 4e4\n";

static char *point_file(const char *name, int id, const char *file)
{
    char path[PATH_MAX + 96];
    snprintf(path, sizeof path, "%s/%s/points/%04d/%s", tmp, name, id, file);
    size_t n;
    return read_all(path, &n);
}

/* Rows of a history table, every one whole (as many fields as the header names,
 * '\n'-terminated); -1 if absent. */
static int whole_rows(const char *name, int id, const char *file)
{
    char *t = point_file(name, id, file);
    if (!t) return -1;
    size_t n = strlen(t);
    ck_assert_msg(n > 0 && t[n - 1] == '\n', "%s of point %d: last row torn", file, id);
    int rows = 0, ncol = 1;
    for (char *c = t; *c != '\n'; c++) ncol += *c == '\t';
    ck_assert_int_ge(ncol, 16);
    for (char *line = t; *line;) {
        char *end = strchr(line, '\n');
        if (line[0] != '#') {
            int fields = 1;
            for (char *c = line; c < end; c++) fields += *c == '\t';
            ck_assert_msg(fields == ncol, "%s of point %d, row %d: %d fields, want %d", file, id, rows, fields, ncol);
            rows++;
        }
        line = end + 1;
    }
    free(t);
    return rows;
}

/* Wait (at most secs) until a point of tmp/NAME has at least rows partial history rows;
 * its id, or -1. */
static int wait_running(const char *name, int npoints, int rows, double secs)
{
    for (double waited = 0; waited < secs; waited += 0.02) {
        for (int id = 0; id < npoints; id++) {
            char *t = point_file(name, id, "history.partial.tsv");
            int lines = 0;
            for (char *c = t; c && *c; c++) lines += *c == '\n';
            free(t);
            if (lines - 2 >= rows) return id;
        }
        struct timespec ts = {0, 20000000L};
        nanosleep(&ts, NULL);
    }
    return -1;
}

/* Counts of the statuses in tmp/NAME/sweep.tsv: complete, interrupted, pending, other. */
static void statuses(const char *name, int c[4])
{
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s/sweep.tsv", tmp, name);
    size_t n;
    char *t = read_all(path, &n);
    ck_assert_ptr_nonnull(t);
    memset(c, 0, 4 * sizeof *c);
    for (char *line = strchr(t, '\n') + 1; *line; line = strchr(line, '\n') + 1) {
        if (strstr(line, "\tcomplete\t") && strstr(line, "\tcomplete\t") < strchr(line, '\n')) c[0]++;
        else if (strstr(line, "\tinterrupted\t") && strstr(line, "\tinterrupted\t") < strchr(line, '\n')) c[1]++;
        else if (strstr(line, "\tpending\t") && strstr(line, "\tpending\t") < strchr(line, '\n')) c[2]++;
        else c[3]++;
    }
    free(t);
}

/* Every interrupted point of tmp/NAME: whole partial rows, if any, and a partial
 * summary that says so, if any; point `running` (seen running with rows) must have
 * both.  A point that was just being started when the signal came may have no files
 * at all (the run ended before it opened its tables): it is rerun like the others.
 * The number of interrupted points. */
static int check_interrupted(const char *name, int npoints, int running)
{
    int k = 0;
    for (int id = 0; id < npoints; id++) {
        char *rec = point_file(name, id, "point.tsv");
        if (!rec || !strstr(rec, "\nstatus\tinterrupted\n")) { free(rec); continue; }
        free(rec);
        int rows = whole_rows(name, id, "history.partial.tsv");
        char *sum = point_file(name, id, "summary.partial.tsv");
        fprintf(stderr, "%s: point %d interrupted with %d whole rows, partial summary %s\n", name, id, rows,
                sum ? (strstr(sum, "\nstatus\tinterrupted\n") ? "status interrupted" : "WRONG") : "none");
        if (id == running) {
            ck_assert_int_gt(rows, 0);
            ck_assert_msg(sum != NULL, "point %d: no partial summary", id);
        }
        ck_assert_msg(!sum || strstr(sum, "\nstatus\tinterrupted\n"), "point %d: partial summary without status interrupted", id);
        free(sum);
        k++;
    }
    return k;
}

START_TEST(parallel_sigterm_then_resume)
{
    /* SIGTERM to the sweep while its pool runs: the queue closes, GNU parallel passes
     * one SIGTERM to the workers and their points, each running point ends as a run does
     * on SIGTERM and is recorded interrupted; exit 143.  The same command again reruns
     * them and runs the rest. */
    char e[16384];
    const char *par[] = {"--engine", "parallel", "--jobs", "2", NULL};
    pid_t pid = sweep_start("pint", SPEC_LONG, par);
    int id = wait_running("pint", 4, 100, 120.0);
    ck_assert_msg(id >= 0, "no point started");
    ck_assert_int_eq(kill(pid, SIGTERM), 0);
    int st = bin_wait(pid);
    err_of("pint", e, sizeof e);
    fprintf(stderr, "%s", e);
    ck_assert_msg(st == 143, "exit %d: %s", st, e);
    int c[4];
    statuses("pint", c);
    fprintf(stderr, "parallel after SIGTERM: %d complete, %d interrupted, %d pending, %d other\n", c[0], c[1], c[2], c[3]);
    ck_assert_int_eq(c[3], 0);
    ck_assert_int_ge(c[1], 1);
    ck_assert_int_eq(check_interrupted("pint", 4, id), c[1]);
    ck_assert_msg(sweep_spec("pint", SPEC_LONG, par, e, sizeof e) == 0, "%s", e);
    statuses("pint", c);
    ck_assert_int_eq(c[0], 4);
    for (int k = 0; k < 4; k++) ck_assert_int_eq(whole_rows("pint", k, "history.tsv"), 3001);
}
END_TEST

/* Lines of squeue for job `job` (0: it has left the queue). */
static int queued(const char *job)
{
    char cmd[256], line[256];
    snprintf(cmd, sizeof cmd, "squeue -h -r -j %s 2>/dev/null", job);
    FILE *q = popen(cmd, "r");
    int n = 0;
    while (q && fgets(line, sizeof line, q)) n++;
    if (q) pclose(q);
    return n;
}

static int count_lines(const char *path, const char *needle)
{
    size_t n;
    char *t = read_all(path, &n);
    int k = 0;
    for (char *c = t; c && (c = strstr(c, needle)); c++) k++;
    free(t);
    return k;
}

/* A second sweep over a folder whose Slurm job still runs submits nothing and runs
 * nothing, naming the job; --attach follows the job to its end. */
static void slurm_live_job_then_attach(void)
{
    char e[16384], job[64] = "", path[PATH_MAX + 64];
    const char *slu[] = {"--engine", "slurm", "--batch", "4", NULL};
    ck_assert_msg(sweep_spec("slive", SPEC_LONG, slu, e, sizeof e) == 0, "%s", e);
    const char *j = strstr(e, "submitted job ");
    ck_assert_msg(j && sscanf(j, "submitted job %63[0-9]", job) == 1, "%s", e);
    ck_assert_msg(wait_running("slive", 4, 100, 120.0) >= 0, "the job ran no point");
    int st = sweep_spec("slive", SPEC_LONG, slu, e, sizeof e);
    fprintf(stderr, "%s", e);
    char want[256];
    snprintf(want, sizeof want, "Slurm job %s of this sweep is still in the queue (", job);
    ck_assert_msg(st == 1 && strstr(e, want) && strstr(e, "nothing run or submitted"), "exit %d: %s", st, e);
    const char *ser[] = {"--engine", "serial", NULL};
    ck_assert_msg(sweep_spec("slive", SPEC_LONG, ser, e, sizeof e) == 1 && strstr(e, want), "%s", e);
    /* nothing submitted: one list, one job */
    snprintf(path, sizeof path, "%s/slive/slurm", tmp);
    ck_assert(exists(path, "list-1.txt") && !exists(path, "list-2.txt"));
    snprintf(path, sizeof path, "%s/slive/slurm/jobids", tmp);
    ck_assert_int_eq(count_lines(path, "\n"), 1);
    const char *att[] = {"--engine", "slurm", "--attach", NULL};
    st = sweep_spec("slive", SPEC_LONG, att, e, sizeof e);
    fprintf(stderr, "%s", e);
    snprintf(want, sizeof want, "attached to Slurm job %s", job);
    ck_assert_msg(st == 0 && strstr(e, want), "exit %d: %s", st, e);
    int c[4];
    statuses("slive", c);
    ck_assert_int_eq(c[0], 4);
    /* every point once: progress.log has four lines, none failed */
    snprintf(path, sizeof path, "%s/slive/progress.log", tmp);
    ck_assert_int_eq(count_lines(path, "\tcomplete\t"), 4);
    ck_assert_int_eq(count_lines(path, "\n"), 4);
    ck_assert_int_eq(queued(job), 0);
}

/* Ctrl-C on a sweep that follows its Slurm job (--wait): the job id was printed before any
 * point completed; the sweep cancels the job and says so, nothing of it stays queued; the
 * running point is interrupted with whole rows and a partial summary, the others of the
 * task never ran; a resume continues the interrupted point from its checkpoint. */
static void slurm_ctrl_c_cancels_then_resume(void)
{
    char e[16384], job[64] = "", path[PATH_MAX + 64], pe[PATH_MAX + 32];
    const char *slu[] = {"--engine", "slurm", "--batch", "4", "--wait", NULL};
    pid_t pid = sweep_start("scan", SPEC_LONG, slu);
    snprintf(pe, sizeof pe, "%s/scan.err", tmp);
    snprintf(path, sizeof path, "%s/scan/progress.log", tmp);
    for (double waited = 0; waited < 60 && !job[0]; waited += 0.01) {
        size_t n;
        char *t = read_all(pe, &n);
        const char *j = t ? strstr(t, "submitted job ") : NULL;
        if (j && sscanf(j, "submitted job %63[0-9]", job) == 1)
            ck_assert_msg(count_lines(path, "\tcomplete\t") == 0, "a point completed before the job id was printed");
        free(t);
        struct timespec ts = {0, 10000000L};
        if (!job[0]) nanosleep(&ts, NULL);
    }
    ck_assert_msg(job[0], "no job id printed");
    int id = wait_running("scan", 4, 100, 120.0);
    ck_assert_msg(id == 0, "the task did not start its first point (%d)", id);
    ck_assert_int_eq(kill(pid, SIGINT), 0);
    int st = bin_wait(pid);
    err_of("scan", e, sizeof e);
    fprintf(stderr, "%s", e);
    ck_assert_msg(st == 130, "exit %d: %s", st, e);
    char want[128];
    snprintf(want, sizeof want, "cancelling job %s (scancel)", job);
    ck_assert_msg(strstr(e, want), "%s", e);
    snprintf(want, sizeof want, "job %s cancelled: nothing of this sweep is left in the queue", job);
    ck_assert_msg(strstr(e, want), "%s", e);
    ck_assert_int_eq(queued(job), 0);
    int c[4];
    statuses("scan", c);
    fprintf(stderr, "slurm after Ctrl-C, job %s: %d complete, %d interrupted, %d pending, %d other\n", job, c[0], c[1],
            c[2], c[3]);
    ck_assert_int_eq(c[1], 1);
    ck_assert_int_eq(c[2], 3);
    ck_assert_int_eq(check_interrupted("scan", 4, 0), 1);
    const char *ser[] = {"--engine", "serial", NULL};
    ck_assert_msg(sweep_spec("scan", SPEC_LONG, ser, e, sizeof e) == 0, "%s", e);
    statuses("scan", c);
    ck_assert_int_eq(c[0], 4);
    ck_assert_int_eq(whole_rows("scan", 0, "history.tsv"), 3001);
    char *rec = point_file("scan", 0, "point.tsv");
    ck_assert_msg(rec && strstr(rec, "\ncontinued\t1\n"), "the interrupted point was not continued: %s", rec);
    free(rec);
}

START_TEST(serial_parallel_agree)
{
    char e[16384];
    const char *ser[] = {"--engine", "serial", NULL};
    ck_assert_msg(sweep("serial", ser, e, sizeof e) == 0, "%s", e);
    const char *par[] = {"--engine", "parallel", "--jobs", "2", "--batch", "1", NULL};
    ck_assert_msg(sweep("parallel", par, e, sizeof e) == 0, "%s", e);
    same("serial", "parallel");
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/parallel", tmp);
    ck_assert(exists(path, "parallel.joblog"));
}
END_TEST

START_TEST(slurm_agrees_and_is_safe)
{
    /* Slurm: 3 array tasks of 2 points, the same table as serial */
    char e[16384], path[PATH_MAX + 64];
    const char *ser[] = {"--engine", "serial", NULL};
    ck_assert_msg(sweep("serial", ser, e, sizeof e) == 0, "%s", e);
    if (cluster_status != 0) {
        ck_assert_msg(!getenv("CI"), "CI: the test Slurm did not start (see %s/*.log)", cluster);
        fprintf(stderr, "engines: Slurm part SKIPPED (needs root and slurm-wlm, munge)\n");
        return;
    }
    char conf[PATH_MAX + 64];
    snprintf(conf, sizeof conf, "%s/slurm.conf", cluster);
    setenv("SLURM_CONF", conf, 1);
    const char *slu[] = {"--engine", "slurm", "--batch", "2", "--wait", NULL};
    int st = sweep("slurm", slu, e, sizeof e);
    fprintf(stderr, "%s", e);
    ck_assert_msg(st == 0, "%s", e);
    ck_assert_msg(strstr(e, "(3 tasks of 2 points)"), "%s", e);
    /* the job's state while it waits and runs, from squeue ("job 1: 3 pending (None)") */
    const char *sub = strstr(e, "submitted job ");
    char jl[96];
    int jn = -1;
    ck_assert(sub && sscanf(sub, "submitted job %d", &jn) == 1);
    snprintf(jl, sizeof jl, "lcebeam: job %d: ", jn);
    ck_assert_msg(strstr(e, jl) && (strstr(strstr(e, jl), "pending (") || strstr(strstr(e, jl), "running")), "%s", e);
    same("serial", "slurm");
    snprintf(path, sizeof path, "%s/slurm", tmp);
    ck_assert(exists(path, "sweep.sbatch"));
    /* --no-submit writes the script only */
    const char *nos[] = {"--engine", "slurm", "--no-submit", NULL};
    ck_assert_msg(sweep("nosubmit", nos, e, sizeof e) == 0, "%s", e);
    snprintf(path, sizeof path, "%s/nosubmit", tmp);
    ck_assert(exists(path, "sweep.sbatch") && !exists(path, "points/0000/summary.tsv"));
    slurm_live_job_then_attach();
    slurm_ctrl_c_cancels_then_resume();
    unsetenv("SLURM_CONF");
}
END_TEST

START_TEST(missing_programs_named)
{
    char e[4096], path[8192];
    snprintf(path, sizeof path, "%s", getenv("PATH") ? getenv("PATH") : "/usr/bin:/bin");
    setenv("PATH", "/nonexistent", 1);
    const char *par[] = {"--engine", "parallel", NULL};
    ck_assert_int_eq(sweep("np", par, e, sizeof e), 2);
    ck_assert_msg(strstr(e, "lcebeam: --engine parallel needs GNU parallel (Debian package parallel)") &&
                      !strchr(strchr(e, '\n') + 1, '\n'), "%s", e);
    const char *slu[] = {"--engine", "slurm", NULL};
    ck_assert_int_eq(sweep("ns", slu, e, sizeof e), 2);
    ck_assert_msg(strstr(e, "lcebeam: --engine slurm needs sbatch (Debian package slurm-client)"), "%s", e);
    /* the default engine falls back to serial, saying so */
    const char *none[] = {NULL};
    ck_assert_msg(sweep("fallback", none, e, sizeof e) == 0, "%s", e);
    ck_assert_msg(strstr(e, "GNU parallel not found (Debian package parallel)"), "%s", e);
    setenv("PATH", path, 1);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("engines");
    TCase *tc = tcase_create("engines");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, serial_parallel_agree);
    tcase_add_test(tc, missing_programs_named);
    tcase_add_test(tc, parallel_sigterm_then_resume);
    suite_add_tcase(s, tc);
    TCase *ts = tcase_create("slurm");
    tcase_add_unchecked_fixture(ts, cluster_setup, cluster_teardown);
    tcase_add_checked_fixture(ts, setup, teardown);
    tcase_set_timeout(ts, 300);
    tcase_add_test(ts, slurm_agrees_and_is_safe);
    suite_add_tcase(s, ts);
    return check_run(s);
}
