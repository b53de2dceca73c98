/* test_output.c -- the run folder (output.h): the lock, complete-or-partial files that
 * name their run, a complete run that survives every run that does not complete, the
 * commit journal completed after a crash at any of its steps, and every failure path of
 * the writers (also under valgrind: `make test` runs this suite with CK_FORK=no under
 * valgrind when it is installed). */
#include <check.h>
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lce_error.h"
#include "output.h"
#include "util_check.h"
#include "util_scene.h"

static char dir[256];

static void setup(void)
{
    snprintf(dir, sizeof dir, "/tmp/lce_out_XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(dir));
}

static void teardown(void)
{
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    ck_assert_int_eq(system(cmd), 0);
}

static int has(const char *name) { return exists(dir, name); }

static const char *const COLS[] = {"t", "a", "b"};

/* The run id of DIR/NAME: line 2 of a table, the run_id line of a summary; "" if none. */
static void run_id_of(const char *name, char *id, size_t len)
{
    char path[512], line[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    id[0] = '\0';
    FILE *f = fopen(path, "r");
    if (!f) return;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (!strncmp(line, "# run_id\t", 9)) { snprintf(id, len, "%.40s", line + 9); break; }
        if (!strncmp(line, "run_id\t", 7)) { snprintf(id, len, "%.40s", line + 7); break; }
    }
    fclose(f);
}

static lce_out *open_ok(int force)
{
    char err[1024];
    lce_out *o = NULL;
    lce_out_opts oo = {force, NULL, NULL};
    ck_assert_msg(lce_out_open(&o, dir, &oo, err, sizeof err) == LCE_OK, "%s", err);
    return o;
}

/* A whole run into dir: tables (names, rows each), finish complete or not; its id. */
static void a_run(int force, const char *const *tables, int rows, int complete, char *id, size_t idlen)
{
    char err[1024], summary[256];
    lce_out *o = open_ok(force);
    snprintf(id, idlen, "%s", lce_out_run_id(o));
    for (int k = 0; tables[k]; k++) {
        lce_table t;
        ck_assert_int_eq(lce_table_open(&t, o, tables[k], 3, COLS), LCE_OK);
        for (int i = 0; i < rows; i++) lce_table_row(&t, (double[]){i, 1.0 / 3.0, -2e-300});
        ck_assert_int_eq(lce_table_close(&t), LCE_OK);
    }
    snprintf(summary, sizeof summary, "run_id\t%s\nstatus\t%s\n", id, complete ? "complete" : "interrupted");
    ck_assert_msg(lce_out_finish(o, summary, complete, err, sizeof err) == LCE_OK, "%s", err);
    lce_out_close(o);
}

static const char *const HIST[] = {"history", NULL};
static const char *const HIST_SHAPES[] = {"history", "shapes", NULL};

/* ---- files ------------------------------------------------------------------------- */

START_TEST(table_is_partial_until_commit)
{
    char err[1024];
    lce_out *o = open_ok(0);
    lce_table t;
    ck_assert_int_eq(lce_table_open(&t, o, "history", 3, COLS), LCE_OK);
    double v[3] = {0.1, 1.0 / 3.0, -2e-300};
    for (int i = 0; i < 3000; i++) lce_table_row(&t, v);   /* several buffer flushes */
    ck_assert(has("history.partial.tsv") && !has("history.tsv"));
    ck_assert_int_eq(lce_table_close(&t), LCE_OK);
    ck_assert(has("history.partial.tsv") && !has("history.tsv"));
    ck_assert_int_eq(lce_out_finish(o, "status\tcomplete\n", 1, err, sizeof err), LCE_OK);
    ck_assert(has("history.tsv") && has("summary.tsv"));
    ck_assert(!has("history.partial.tsv") && !has("summary.partial.tsv") && !has(".lcebeam.commit"));
    /* line 1: the columns (docs/output.md), line 2: the run, then full-precision rows */
    char path[512], line[256], id[64];
    snprintf(path, sizeof path, "%s/history.tsv", dir);
    FILE *f = fopen(path, "r");
    ck_assert_ptr_nonnull(f);
    ck_assert_ptr_nonnull(fgets(line, sizeof line, f));
    ck_assert_str_eq(line, "# t\ta\tb\n");
    ck_assert_ptr_nonnull(fgets(line, sizeof line, f));
    snprintf(id, sizeof id, "# run_id\t%s\n", lce_out_run_id(o));
    ck_assert_str_eq(line, id);
    double a, b, c;
    ck_assert_int_eq(fscanf(f, "%lf\t%lf\t%lf\n", &a, &b, &c), 3);
    ck_assert(a == v[0] && b == v[1] && c == v[2]);
    int rows = 1;
    while (fgets(line, sizeof line, f)) rows++;
    fclose(f);
    ck_assert_int_eq(rows, 3000);
    /* the summary names the run's files */
    snprintf(path, sizeof path, "%s/summary.tsv", dir);
    size_t n;
    char *s = read_all(path, &n);
    ck_assert_ptr_nonnull(strstr(s, "files\thistory.tsv summary.tsv\n"));
    free(s);
    lce_out_close(o);
}
END_TEST

START_TEST(run_id_format)
{
    char id[64];
    a_run(0, HIST, 1, 1, id, sizeof id);
    /* YYYYMMDDTHHMMSSZ-xxxxxx */
    ck_assert_uint_eq(strlen(id), 23);
    ck_assert(id[8] == 'T' && id[15] == 'Z' && id[16] == '-');
    char again[64];
    a_run(1, HIST, 1, 1, again, sizeof again);
    ck_assert_str_ne(id, again);
}
END_TEST

/* ---- the lock ----------------------------------------------------------------------- */

/* Names, sizes and modification times of every entry of dir, as one string. */
static void listing(char *buf, size_t len)
{
    DIR *d = opendir(dir);
    ck_assert_ptr_nonnull(d);
    size_t o = 0;
    struct dirent *e;
    buf[0] = '\0';
    while ((e = readdir(d))) {
        char p[512];
        struct stat st;
        if (!strcmp(e->d_name, "..")) continue;   /* others change /tmp */
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        ck_assert_int_eq(lstat(p, &st), 0);
        o += (size_t)snprintf(buf + o, len - o, "%s %lld %lld.%09ld\n", e->d_name, (long long)st.st_size,
                              (long long)st.st_mtim.tv_sec, st.st_mtim.tv_nsec);
    }
    closedir(d);
}

START_TEST(second_run_is_refused_and_touches_nothing)
{
    char err[1024], before[4096], after[4096], id[64];
    a_run(0, HIST, 5, 1, id, sizeof id);
    lce_out *o = open_ok(1);
    lce_table t;
    ck_assert_int_eq(lce_table_open(&t, o, "history", 3, COLS), LCE_OK);
    lce_table_row(&t, (double[]){1, 2, 3});
    ck_assert_int_eq(lce_table_flush(&t), LCE_OK);
    listing(before, sizeof before);
    for (int force = 0; force < 2; force++) {
        lce_out *o2 = (lce_out *)1;
        lce_out_opts oo = {force, NULL, NULL};
        ck_assert_int_eq(lce_out_open(&o2, dir, &oo, err, sizeof err), LCE_EBUSY);
        ck_assert_ptr_null(o2);
        char pid[32];
        snprintf(pid, sizeof pid, "pid %ld", (long)getpid());
        fprintf(stderr, "busy: %s\n", err);
        ck_assert_msg(strstr(err, dir) && strstr(err, pid) && strstr(err, lce_out_run_id(o)), "%s", err);
    }
    listing(after, sizeof after);
    ck_assert_str_eq(before, after);
    ck_assert_int_eq(lce_table_close(&t), LCE_OK);
    lce_out_close(o);
    /* released: the next run gets it (and removes the dead run's partial file) */
    lce_out *o3 = open_ok(1);
    ck_assert(!has("history.partial.tsv"));
    lce_out_close(o3);
}
END_TEST

/* ---- a complete run survives ----------------------------------------------------------- */

START_TEST(complete_run_refused_without_force)
{
    char err[1024], id[64], before[4096], after[4096];
    a_run(0, HIST, 5, 1, id, sizeof id);
    listing(before, sizeof before);
    lce_out *o = NULL;
    ck_assert_int_eq(lce_out_open(&o, dir, NULL, err, sizeof err), LCE_EEXIST);
    ck_assert_ptr_null(o);
    fprintf(stderr, "complete: %s\n", err);
    ck_assert_msg(strstr(err, dir) && strstr(err, id) && strstr(err, "--force"), "%s", err);
    listing(after, sizeof after);
    ck_assert_str_eq(before, after);
}
END_TEST

START_TEST(forced_run_replaces_only_when_complete)
{
    char a[64], b[64], c[64], id[64];
    a_run(0, HIST_SHAPES, 5, 1, a, sizeof a);
    /* B does not complete: A's files stay, B's partial files name B */
    a_run(1, HIST_SHAPES, 3, 0, b, sizeof b);
    const char *const complete[] = {"history.tsv", "shapes.tsv", "summary.tsv"};
    for (int i = 0; i < 3; i++) {
        run_id_of(complete[i], id, sizeof id);
        ck_assert_msg(!strcmp(id, a), "%s: %s, want %s", complete[i], id, a);
    }
    const char *const partial[] = {"history.partial.tsv", "shapes.partial.tsv", "summary.partial.tsv"};
    for (int i = 0; i < 3; i++) {
        run_id_of(partial[i], id, sizeof id);
        ck_assert_msg(!strcmp(id, b), "%s: %s, want %s", partial[i], id, b);
    }
    /* C writes no shapes and completes: A's shapes go with A, B's partials with B */
    a_run(1, HIST, 2, 1, c, sizeof c);
    ck_assert(!has("shapes.tsv") && !has("history.partial.tsv") && !has("shapes.partial.tsv"));
    ck_assert(!has("summary.partial.tsv"));
    run_id_of("history.tsv", id, sizeof id);
    ck_assert_str_eq(id, c);
    run_id_of("summary.tsv", id, sizeof id);
    ck_assert_str_eq(id, c);
}
END_TEST

START_TEST(stale_partial_files_removed_others_kept)
{
    const char *const stale[] = {"history.partial.tsv", "foo_2.partial.tsv", "checkpoint.partial.bin", ".lcebeam.tmp"};
    const char *const keep[] = {"notes.txt", "my.partial.tsv.bak", "a-b.partial.tsv"};
    for (int i = 0; i < 4; i++) {
        char p[512];
        snprintf(p, sizeof p, "%s/%s", dir, stale[i]);
        FILE *f = fopen(p, "w");
        fputs("x\n", f);
        fclose(f);
    }
    for (int i = 0; i < 3; i++) {
        char p[512];
        snprintf(p, sizeof p, "%s/%s", dir, keep[i]);
        FILE *f = fopen(p, "w");
        fputs("x\n", f);
        fclose(f);
    }
    lce_out *o = open_ok(0);
    for (int i = 0; i < 4; i++) ck_assert_msg(!has(stale[i]), "%s kept", stale[i]);
    for (int i = 0; i < 3; i++) ck_assert_msg(has(keep[i]), "%s removed", keep[i]);
    lce_out_close(o);
}
END_TEST

/* ---- a crash at every step of a commit ------------------------------------------------ */

/* While summary.tsv exists, every complete table present belongs to its run. */
static void assert_consistent(const char *when)
{
    char s[64], id[64];
    if (!has("summary.tsv")) return;
    run_id_of("summary.tsv", s, sizeof s);
    const char *const tables[] = {"history.tsv", "shapes.tsv", "profiles.tsv"};
    for (int i = 0; i < 3; i++) {
        if (!has(tables[i])) continue;
        run_id_of(tables[i], id, sizeof id);
        ck_assert_msg(!strcmp(id, s), "%s: %s of run %s beside summary.tsv of run %s", when, tables[i], id, s);
    }
}

/* Replay the first k steps of B's commit by hand (the journal's steps, in its order),
 * then open the folder as the next run would: it completes B's commit. */
START_TEST(commit_completed_after_a_crash_at_any_step)
{
    static const char *const STEPS[][3] = {
        {"remove", "summary.tsv", NULL}, {"remove", "shapes.tsv", NULL},
        {"rename", "history.partial.tsv", "history.tsv"}, {"rename", "summary.partial.tsv", "summary.tsv"},
    };
    const int nsteps = 4;
    for (int k = 0; k <= nsteps + 1; k++) {
        char a[64], b[64], id[64], err[1024], p[512], q[512];
        teardown();
        setup();
        a_run(0, HIST_SHAPES, 4, 1, a, sizeof a);
        a_run(1, HIST, 2, 0, b, sizeof b);      /* B's files, as at its commit */
        snprintf(p, sizeof p, "%s/.lcebeam.commit", dir);
        FILE *f = fopen(p, "w");
        fprintf(f, "lcebeam commit 1\nrun_id %s\n", b);
        for (int i = 0; i < nsteps; i++)
            fprintf(f, "%s %s%s%s\n", STEPS[i][0], STEPS[i][1], STEPS[i][2] ? " " : "", STEPS[i][2] ? STEPS[i][2] : "");
        fprintf(f, "end\n");
        fclose(f);
        for (int i = 0; i < k && i < nsteps; i++) {
            snprintf(p, sizeof p, "%s/%s", dir, STEPS[i][1]);
            if (!strcmp(STEPS[i][0], "remove")) ck_assert_int_eq(unlink(p), 0);
            else {
                snprintf(q, sizeof q, "%s/%s", dir, STEPS[i][2]);
                ck_assert_int_eq(rename(p, q), 0);
            }
            assert_consistent("during the commit");
        }
        if (k > nsteps) { /* every step done, only the journal left */ }
        lce_out *o = NULL;
        ck_assert_int_eq(lce_out_open(&o, dir, NULL, err, sizeof err), LCE_EEXIST);
        ck_assert_msg(strstr(err, b) != NULL, "crash after step %d: %s", k, err);
        ck_assert(!has(".lcebeam.commit") && !has("shapes.tsv") && !has("summary.partial.tsv"));
        run_id_of("history.tsv", id, sizeof id);
        ck_assert_str_eq(id, b);
        assert_consistent("after recovery");
    }
}
END_TEST

/* ---- failure paths ---------------------------------------------------------------------- */

START_TEST(failures_are_clean)
{
    char err[1024], p[512];
    lce_out *o = NULL;
    /* the folder cannot be made */
    ck_assert_int_eq(lce_out_open(&o, "/proc/lce_no/such", NULL, err, sizeof err), LCE_EIO);
    ck_assert_ptr_null(o);
    ck_assert_ptr_nonnull(strstr(err, "cannot create"));
    snprintf(p, sizeof p, "%s/file", dir);
    FILE *f = fopen(p, "w");
    fclose(f);
    ck_assert_int_eq(lce_out_open(&o, p, NULL, err, sizeof err), LCE_EIO);
    /* a table that cannot be created (a directory in its way) */
    o = open_ok(0);
    snprintf(p, sizeof p, "%s/history.partial.tsv", dir);
    ck_assert_int_eq(mkdir(p, 0755), 0);
    lce_table t;
    ck_assert_int_eq(lce_table_open(&t, o, "history", 3, COLS), LCE_EIO);
    ck_assert_int_eq(t.open, 0);
    ck_assert_int_eq(lce_table_close(&t), LCE_OK);
    ck_assert_int_eq(lce_table_open(&t, o, "x", 0, COLS), LCE_EARG);
    /* writes that fail (disk full): the header goes first to NAME.partial.tsv.new */
    snprintf(p, sizeof p, "%s/full.partial.tsv.new", dir);
    ck_assert_int_eq(symlink("/dev/full", p), 0);
    ck_assert_int_eq(lce_table_open(&t, o, "full", 3, COLS), LCE_EIO);
    /* the summary cannot be written */
    snprintf(p, sizeof p, "%s/summary.partial.tsv", dir);
    ck_assert_int_eq(mkdir(p, 0755), 0);
    ck_assert_int_eq(lce_out_finish(o, "status\tx\n", 0, err, sizeof err), LCE_EIO);
    ck_assert_ptr_nonnull(strstr(err, "summary.partial.tsv"));
    lce_out_close(o);
    lce_out_close(NULL);
}
END_TEST

/* A commit that cannot rename: EIO naming the file; the journal stays, and the next open
 * of the folder says so again rather than present a mixed folder as complete. */
START_TEST(failed_commit_is_reported)
{
    char err[1024], p[512], id[64];
    a_run(0, HIST, 2, 1, id, sizeof id);
    lce_out *o = open_ok(1);
    lce_table t;
    ck_assert_int_eq(lce_table_open(&t, o, "history", 3, COLS), LCE_OK);
    ck_assert_int_eq(lce_table_close(&t), LCE_OK);
    ck_assert_int_eq(lce_table_open(&t, o, "shapes", 3, COLS), LCE_OK);
    ck_assert_int_eq(lce_table_close(&t), LCE_OK);
    snprintf(p, sizeof p, "%s/shapes.tsv", dir);
    ck_assert_int_eq(mkdir(p, 0755), 0);
    snprintf(p, sizeof p, "%s/shapes.tsv/x", dir);
    ck_assert_int_eq(mkdir(p, 0755), 0);     /* a non-empty directory: rename fails */
    ck_assert_int_eq(lce_out_finish(o, "status\tcomplete\n", 1, err, sizeof err), LCE_EIO);
    fprintf(stderr, "failed commit: %s\n", err);
    ck_assert_ptr_nonnull(strstr(err, "shapes"));
    ck_assert(!has("summary.tsv") && has(".lcebeam.commit"));
    lce_out_close(o);
    lce_out *o2 = NULL;
    ck_assert_int_eq(lce_out_open(&o2, dir, NULL, err, sizeof err), LCE_EIO);
    ck_assert_ptr_nonnull(strstr(err, "shapes"));
}
END_TEST

/* lce_split_run when one of its tables cannot be opened (issue 12: it closed tables it
 * never opened): LCE_EIO, stage "output", nothing leaked or read uninitialized. */
START_TEST(split_run_with_a_table_in_the_way)
{
    const char *const names[] = {"history.partial.tsv", "shapes.partial.tsv", "profiles.partial.tsv"};
    for (int k = 0; k < 3; k++) {
        char p[512], err[1024];
        teardown();
        setup();
        snprintf(p, sizeof p, "%s/%s", dir, names[k]);
        ck_assert_int_eq(mkdir(p, 0755), 0);
        lce_params prm;
        load(&prm, "bend");
        set(&prm, "t_end=0.2");
        lce_split *s = lce_split_alloc(&prm, NULL);
        ck_assert_ptr_nonnull(s);
        lce_out *o = open_ok(0);
        ck_assert_int_eq(lce_split_run(s, o, NULL, NULL, NULL), LCE_EIO);
        const char *stage;
        double ft, fr;
        lce_split_failure(s, &stage, &ft, &fr);
        ck_assert_str_eq(stage, "output");
        ck_assert_ptr_nonnull(lce_out_error(o));
        ck_assert_msg(strstr(lce_out_error(o), names[k]) != NULL, "%s", lce_out_error(o));
        ck_assert_int_eq(lce_out_finish(o, "status\tcannot write output\n", 0, err, sizeof err), LCE_OK);
        lce_out_close(o);
        lce_split_free(s);
        ck_assert(!has("history.tsv") && has("summary.partial.tsv"));
    }
}
END_TEST

/* A continued run's table (lce_out_resume): the earlier rows up to the checkpoint's
 * length with the new run id, then appended rows; refused (EIO, nothing leaked) when the
 * source names another run, is shorter than the checkpoint says, or does not end a row
 * there; the earlier run's complete files stay until the new run commits. */
START_TEST(continued_tables)
{
    char a[64], err[1024], path[512], line[256];
    a_run(0, HIST, 10, 1, a, sizeof a);
    snprintf(path, sizeof path, "%s/history.tsv", dir);
    size_t n;
    char *old = read_all(path, &n);
    ck_assert_ptr_nonnull(old);
    /* the length of the header and the first 4 rows */
    long long keep = 0;
    for (int lines = 0; lines < 6; keep++) lines += old[keep] == '\n';
    static const struct { const char *id; long long bytes; int ok; } C[] = {
        {NULL, 0, 1}, {"20990101T000000Z-000000", 0, 0}, {NULL, 1 << 20, 0}, {NULL, -1, 0}};
    for (size_t k = 0; k < sizeof C / sizeof *C; k++) {
        lce_out_resume res = {0, C[k].id ? C[k].id : a, 1, {"history"}, {C[k].bytes ? C[k].bytes : keep}};
        if (C[k].bytes < 0) res.bytes[0] = keep - 3;   /* inside a row */
        lce_out_opts oo = {1, NULL, &res};
        lce_out *o = NULL;
        ck_assert_msg(lce_out_open(&o, dir, &oo, err, sizeof err) == LCE_OK, "%s", err);
        lce_table t;
        int rc = lce_table_open(&t, o, "history", 3, COLS);
        if (!C[k].ok) {
            ck_assert_int_eq(rc, LCE_EIO);
            ck_assert_ptr_nonnull(lce_out_error(o));
            fprintf(stderr, "continued table refused: %s\n", lce_out_error(o));
            lce_out_close(o);
            ck_assert(!has("history.partial.tsv"));
            continue;
        }
        ck_assert_int_eq(rc, LCE_OK);
        lce_table_row(&t, (double[]){99, 1, 2});
        ck_assert_int_eq(lce_table_close(&t), LCE_OK);
        /* meanwhile the complete run is untouched */
        size_t m;
        char *now = read_all(path, &m);
        ck_assert(m == n && !memcmp(now, old, n));
        free(now);
        ck_assert_int_eq(lce_out_finish(o, "status\tcomplete\n", 1, err, sizeof err), LCE_OK);
        char id[64];
        snprintf(id, sizeof id, "%s", lce_out_run_id(o));
        lce_out_close(o);
        FILE *f = fopen(path, "r");
        ck_assert_ptr_nonnull(f);
        int rows = 0;
        char last[256] = "";
        ck_assert_ptr_nonnull(fgets(line, sizeof line, f));
        ck_assert_str_eq(line, "# t\ta\tb\n");
        ck_assert_ptr_nonnull(fgets(line, sizeof line, f));
        ck_assert(!strncmp(line + 9, id, strlen(id)));
        while (fgets(line, sizeof line, f)) { rows++; snprintf(last, sizeof last, "%s", line); }
        fclose(f);
        ck_assert_int_eq(rows, 5);   /* 4 kept + 1 appended */
        ck_assert_str_eq(last, "99\t1\t2\n");
        free(old);
        old = read_all(path, &n);
        snprintf(a, sizeof a, "%s", id);
    }
    free(old);
}
END_TEST

/* lce_fmt_g17 against snprintf "%.17g": random bit patterns over every exponent, random
 * values of the tables' range, neighbours of powers of ten (where the exponent and the
 * round-up carry change), exact ties of 18 significant digits (m 2^-25: ties to even)
 * and the values it hands to snprintf (zero, subnormal, huge, non-finite). */
static void fmt_same(double v, int *bad)
{
    char a[32], b[32];
    int na = lce_fmt_g17(a, v), nb = snprintf(b, sizeof b, "%.17g", v);
    if (na != nb || strcmp(a, b) != 0) {
        if (*bad < 5) fprintf(stderr, "fmt_g17: %a: '%s', printf '%s'\n", v, a, b);
        (*bad)++;
    }
}

START_TEST(fmt_g17_is_printf)
{
    int bad = 0, n = 0;
    uint64_t x = 88172645463325252ULL;
    for (int i = 0; i < 10000; i++, n += 2) {
        x ^= x << 13; x ^= x >> 7; x ^= x << 17;   /* xorshift64 */
        double v;
        memcpy(&v, &x, sizeof v);
        fmt_same(v, &bad);
        fmt_same(ldexp((double)(x >> 11), -53 - (int)(x % 90)) * ((x & 1) ? -1.0 : 1.0), &bad);
    }
    for (int p = -20; p <= 20; p++) {
        const double t = pow(10.0, p);
        double lo = t, hi = t;
        for (int j = 0; j < 40; j++, n += 2) {
            lo = nextafter(lo, 0.0);
            hi = nextafter(hi, INFINITY);
            fmt_same(lo, &bad);
            fmt_same(hi, &bad);
        }
        fmt_same(t, &bad);
        fmt_same(9.99999999999999999 * t, &bad);
        n += 2;
    }
    for (int j = 1; j < 4000; j += 2, n++) fmt_same(ldexp((double)j, -25), &bad);
    const double special[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 5e-324, 1e300, 1e16,
                              9999999999999998.0, 1e-16, 0.1, 0.3, 2.0 / 3.0, INFINITY,
                              -INFINITY, NAN, 0.0001, 0.00012345678901234567, 123456.5};
    for (size_t j = 0; j < sizeof special / sizeof *special; j++, n++) fmt_same(special[j], &bad);
    fprintf(stderr, "fmt_g17: %d values, %d differ from printf\n", n, bad);
    ck_assert_int_eq(bad, 0);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("output");
    TCase *tc = tcase_create("folder");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, table_is_partial_until_commit);
    tcase_add_test(tc, run_id_format);
    tcase_add_test(tc, second_run_is_refused_and_touches_nothing);
    tcase_add_test(tc, complete_run_refused_without_force);
    tcase_add_test(tc, forced_run_replaces_only_when_complete);
    tcase_add_test(tc, stale_partial_files_removed_others_kept);
    tcase_add_test(tc, commit_completed_after_a_crash_at_any_step);
    tcase_add_test(tc, failures_are_clean);
    tcase_add_test(tc, failed_commit_is_reported);
    tcase_add_test(tc, split_run_with_a_table_in_the_way);
    tcase_add_test(tc, continued_tables);
    tcase_add_test(tc, fmt_g17_is_printf);
    suite_add_tcase(s, tc);
    return check_run(s);
}
