/* test_api.c -- the public C API (include/lcebeam.h) call by call, bad input included,
 * against the command line ($LCE_BIN): the same scene gives the same history bit for bit
 * as history.tsv, the same eigenvalue as stability.tsv, the same critical J as
 * summary.tsv, the same fit as fit.tsv, fit_corr.tsv and fit_history.tsv, the same
 * messages; and two runs in two threads at once give exactly the bits each gives alone. */
#include <check.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lcebeam.h"
#include "lce_alloc.h"
#include "params.h"
#include "util_check.h"
#include "util_scene.h"

static char bin[PATH_MAX], root[PATH_MAX], tmp[PATH_MAX];
static table_t tab;   /* 1 MB: not on the stack */

static void setup(void) { bin_setup(bin, root, tmp, "api"); }
static void teardown(void) { bin_teardown(tmp); }

/* `lcebeam ARGS... --out TMP/SUB --force`; asserts exit status 0. */
static void cli(const char *sub, const char *const *args)
{
    const char *a[32];
    char dir[PATH_MAX + 64], o[PATH_MAX + 64], e[PATH_MAX + 64];
    int n = 0;
    while (args[n]) { a[n] = args[n]; n++; }
    snprintf(dir, sizeof dir, "%s/%s", tmp, sub);
    a[n++] = "--out";
    a[n++] = dir;
    a[n++] = "--force";
    a[n] = NULL;
    snprintf(o, sizeof o, "%s/%s.out", tmp, sub);
    snprintf(e, sizeof e, "%s/%s.err", tmp, sub);
    ck_assert_int_eq(bin_wait(bin_spawn(bin, root, a, o, e)), 0);
}

static lcebeam_scene *builtin(const char *name)
{
    lcebeam_scene *sc = NULL;
    char err[512];
    ck_assert_int_eq(lcebeam_scene_load_builtin(name, &sc, err, sizeof err), LCEBEAM_OK);
    return sc;
}

/* Every column of run's history equals the table TMP/SUB/history.tsv bit for bit. */
static void same_history(lcebeam_run *run, const char *sub)
{
    char dir[PATH_MAX + 64];
    snprintf(dir, sizeof dir, "%s/%s", tmp, sub);
    read_table(dir, "history", &tab);
    ck_assert_int_eq(tab.nc, lcebeam_run_ncols(run));
    ck_assert_int_eq(tab.n, (int)lcebeam_run_nrows(run));
    for (int j = 0; j < tab.nc; j++) {
        ck_assert_str_eq(tab.name[j], lcebeam_run_column_name(run, j));
        long n;
        const double *c = lcebeam_run_column(run, tab.name[j], &n);
        ck_assert_ptr_nonnull(c);
        for (int i = 0; i < tab.n; i++)
            if (!(isnan(c[i]) && isnan(tab.v[i][j])) && memcmp(&c[i], &tab.v[i][j], sizeof(double)))
                ck_abort_msg("%s row %d column %s: %.17g (API) != %.17g (history.tsv)", sub, i, tab.name[j], c[i],
                             tab.v[i][j]);
    }
}

START_TEST(version_and_codes)
{
    char v[64];
    snprintf(v, sizeof v, "%d.%d.%d", LCEBEAM_VERSION_MAJOR, LCEBEAM_VERSION_MINOR, LCEBEAM_VERSION_PATCH);
    ck_assert_str_eq(lcebeam_version(), v);   /* the header's and VERSION's (the build's) agree */
    ck_assert_int_eq(lcebeam_version_number(), LCEBEAM_VERSION_NUMBER);
    ck_assert_ptr_nonnull(lcebeam_build());
    for (int c = 0; c >= LCEBEAM_ESTATE; c--) {
        ck_assert_ptr_nonnull(lcebeam_strerror(c));
        ck_assert_str_ne(lcebeam_strerror(c), "unknown error");
    }
    ck_assert_str_eq(lcebeam_strerror(-99), "unknown error");
}
END_TEST

START_TEST(keys_and_builtin_scenes)
{
    ck_assert_int_eq(lcebeam_nkeys(), lce_params_nkeys());
    lcebeam_key k;
    int j = lcebeam_key_find("J");
    ck_assert_int_ge(j, 0);
    ck_assert_int_eq(lcebeam_key_info(j, &k), LCEBEAM_OK);
    ck_assert_str_eq(k.name, "J");
    ck_assert_str_eq(k.unit, "W/m^2");
    ck_assert_int_eq(k.kind, LCEBEAM_KEY_REAL);
    ck_assert_ptr_null(k.def_word);
    ck_assert_int_eq(lcebeam_key_info(lcebeam_key_find("bc"), &k), LCEBEAM_OK);
    ck_assert_int_eq(k.kind, LCEBEAM_KEY_WORD);
    ck_assert_str_eq(k.words[(int)k.def], k.def_word);
    ck_assert_int_eq(lcebeam_key_info(-1, &k), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_key_info(lcebeam_nkeys(), &k), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_key_info(0, NULL), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_key_find("nope"), -1);
    ck_assert_int_eq(lcebeam_key_find(NULL), -1);
    int bend = 0;
    for (int i = 0; i < lcebeam_nscenes(); i++) bend |= !strcmp(lcebeam_scene_builtin_name(i), "bend");
    ck_assert(bend);
    ck_assert_ptr_null(lcebeam_scene_builtin_name(lcebeam_nscenes()));
}
END_TEST

START_TEST(scene_calls)
{
    char err[1024], a[16384], b[16384];
    lcebeam_scene *f = NULL, *s = builtin("bend"), *c = NULL, *d = NULL;
    ck_assert_int_eq(lcebeam_scene_load("data/bend.scene", &f, err, sizeof err), LCEBEAM_OK);
    /* the embedded scene is the file */
    ck_assert_int_gt(lcebeam_scene_write(f, a, sizeof a), 0);
    ck_assert_int_gt(lcebeam_scene_write(s, b, sizeof b), 0);
    ck_assert_str_eq(a, b);
    ck_assert_str_eq(lcebeam_scene_name(s), "bend");
    /* missing file, unknown builtin, a bad line: the command line's messages, no handle */
    ck_assert_int_eq(lcebeam_scene_load("data/nope.scene", &c, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_null(c);
    ck_assert_str_eq(err, "data/nope.scene: cannot open: No such file or directory");
    ck_assert_int_eq(lcebeam_scene_load_builtin("nope", &c, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_null(c);
    ck_assert_ptr_nonnull(strstr(err, "no shipped scene 'nope' (shipped: bend"));
    const char *bad = "J = 400\nJx = 3\n";
    ck_assert_int_eq(lcebeam_scene_load_string("mine.scene", bad, strlen(bad), &c, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_null(c);
    ck_assert_ptr_nonnull(strstr(err, "mine.scene:2: key 'Jx'"));
    const char *good = "J = 800\ninertia = on\n";
    ck_assert_int_eq(lcebeam_scene_load_string("mine.scene", good, strlen(good), &c, err, sizeof err), LCEBEAM_OK);
    ck_assert_str_eq(lcebeam_scene_name(c), "mine");
    ck_assert_double_eq(lcebeam_scene_get_real(c, "J"), 800);
    ck_assert_double_eq(lcebeam_scene_get_real(c, "inertia"), 1);
    lcebeam_scene_free(c);
    c = NULL;
    ck_assert_int_eq(lcebeam_scene_new(&c, err, sizeof err), LCEBEAM_OK);
    lcebeam_key kj;
    ck_assert_int_eq(lcebeam_key_info(lcebeam_key_find("J"), &kj), LCEBEAM_OK);
    ck_assert_double_eq(lcebeam_scene_get_real(c, "J"), kj.def);   /* the defaults */
    ck_assert_str_eq(lcebeam_scene_name(c), "scene");
    /* set: the --set path and its messages (an unknown key with its suggestion, a value
     * out of range); the scene unchanged on failure */
    lce_params ref;
    char want[1024];
    lce_params_defaults(&ref);
    ck_assert_int_eq(lcebeam_scene_set(s, "Jx", "3"), LCEBEAM_EPARSE);
    ck_assert_int_ne(lce_params_set(&ref, "Jx=3", want, sizeof want), LCE_OK);
    ck_assert_str_eq(lcebeam_scene_errmsg(s), want);
    ck_assert_ptr_nonnull(strstr(want, "--set: key 'Jx'"));
    ck_assert_int_eq(lcebeam_scene_set(s, "J", "-5"), LCEBEAM_EPARSE);
    ck_assert_int_ne(lce_params_set(&ref, "J=-5", want, sizeof want), LCE_OK);
    ck_assert_str_eq(lcebeam_scene_errmsg(s), want);
    ck_assert_int_eq(lcebeam_scene_set(s, "J", "abc"), LCEBEAM_EPARSE);
    ck_assert_double_eq(lcebeam_scene_get_real(s, "J"), 400);
    ck_assert_int_eq(lcebeam_scene_set(s, "J", "800"), LCEBEAM_OK);
    ck_assert_str_eq(lcebeam_scene_errmsg(s), "");
    ck_assert_int_eq(lcebeam_scene_get(s, "J", a, sizeof a), LCEBEAM_OK);
    ck_assert_str_eq(a, "800");
    ck_assert_int_eq(lcebeam_scene_get(s, "J", a, 2), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_get(s, "nope", a, sizeof a), LCEBEAM_EARG);
    ck_assert(isnan(lcebeam_scene_get_real(s, "nope")));
    ck_assert_int_eq(lcebeam_scene_set_real(s, "J", 0.1), LCEBEAM_OK);
    ck_assert_double_eq(lcebeam_scene_get_real(s, "J"), 0.1);
    ck_assert_int_eq(lcebeam_scene_set_real(s, "bc", 0), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_get(s, "bc", a, sizeof a), LCEBEAM_OK);
    ck_assert_str_eq(a, "clamped-clamped");
    ck_assert_int_eq(lcebeam_scene_set(s, "bc", "clamped-free"), LCEBEAM_OK);
    /* copy: independent */
    ck_assert_int_eq(lcebeam_scene_copy(s, &d), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_set(d, "J", "5"), LCEBEAM_OK);
    ck_assert_double_eq(lcebeam_scene_get_real(s, "J"), 0.1);
    /* the unit-slip warnings */
    ck_assert_int_eq(lcebeam_scene_nwarnings(s), 0);
    ck_assert_int_eq(lcebeam_scene_set(s, "T_env", "23"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_nwarnings(s), 1);
    ck_assert_str_eq(lcebeam_scene_warning(s, 0), "T_env = 23 K is below 150 K: kelvin? (if Celsius was meant, T_env = 296.15)");
    ck_assert_ptr_null(lcebeam_scene_warning(s, 1));
    /* validate: the cross-key checks, located */
    ck_assert_int_eq(lcebeam_scene_validate(s), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_set(s, "lit_from", "0.9"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_set(s, "lit_to", "0.2"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_validate(s), LCEBEAM_EPARSE);
    ck_assert_ptr_nonnull(strstr(lcebeam_scene_errmsg(s), "--set: key 'lit_"));
    lcebeam_run *r = NULL;
    ck_assert_int_eq(lcebeam_run_new(s, &r, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_null(r);
    ck_assert_str_eq(err, lcebeam_scene_errmsg(s));
    /* NULL handles */
    ck_assert_int_eq(lcebeam_scene_set(NULL, "J", "1"), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_set(s, NULL, "1"), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_get(NULL, "J", a, sizeof a), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_validate(NULL), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_write(NULL, a, sizeof a), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_nwarnings(NULL), 0);
    ck_assert_ptr_null(lcebeam_scene_name(NULL));
    lcebeam_scene *z = s;
    ck_assert_int_eq(lcebeam_scene_copy(NULL, &z), LCEBEAM_EARG);
    ck_assert_ptr_null(z);   /* *out NULL on failure */
    ck_assert_int_eq(lcebeam_scene_load(NULL, &z, err, sizeof err), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_load("data/bend.scene", NULL, err, sizeof err), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_new(NULL, &r, err, sizeof err), LCEBEAM_EARG);
    lcebeam_scene_free(NULL);
    lcebeam_scene_free(c);
    lcebeam_scene_free(d);
    lcebeam_scene_free(s);
    lcebeam_scene_free(f);
}
END_TEST

static int rows_seen(void *ctx, const double *v, int n)
{
    long *k = ctx;
    (void)v;
    (void)n;
    return ++*k == 5;   /* cancel after the fifth row (the cancel test) */
}
static int rows_count(void *ctx, const double *v, int n)
{
    (void)v;
    (void)n;
    ++*(long *)ctx;
    return 0;
}

/* What the command line takes from the API (issue 23): --set as given, where a key was
 * set, the "did you mean", the discretization comment of `lcebeam params`; the texts are
 * the program's (test_cli and test_params pin its output). */
START_TEST(scene_calls_of_the_cli)
{
    ck_assert_str_eq(lcebeam_key_suggest("Jx"), "J");
    ck_assert_ptr_null(lcebeam_key_suggest("zzzzzzzzzz"));
    ck_assert_ptr_null(lcebeam_key_suggest(NULL));
    lcebeam_scene *s = builtin("bend");
    char a[64], d[512];
    /* bend.scene gives L on its line 4; a scene of defaults gives no key (0) */
    ck_assert_int_eq(lcebeam_scene_key_line(s, "L"), 4);
    ck_assert_int_eq(lcebeam_scene_key_line(s, "nope"), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_key_line(NULL, "L"), LCEBEAM_EARG);
    lcebeam_scene *def = NULL;
    ck_assert_int_eq(lcebeam_scene_new(&def, NULL, 0), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_key_line(def, "L"), 0);
    /* set_arg: the argument as given */
    ck_assert_int_eq(lcebeam_scene_set_arg(s, "L=6e-3"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_key_line(s, "L"), -1);
    ck_assert_int_eq(lcebeam_scene_get(s, "L", a, sizeof a), LCEBEAM_OK);
    ck_assert_str_eq(a, "0.0060000000000000001");
    ck_assert_int_eq(lcebeam_scene_set_arg(s, "L"), LCEBEAM_EPARSE);
    ck_assert_str_eq(lcebeam_scene_errmsg(s), "--set: key 'L': missing '=' (expected key=value)");
    ck_assert_int_eq(lcebeam_scene_set_arg(s, "L=-1"), LCEBEAM_EPARSE);
    ck_assert_double_eq(lcebeam_scene_get_real(s, "L"), 6e-3);   /* unchanged */
    ck_assert_int_eq(lcebeam_scene_set_arg(NULL, "L=1"), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_set_arg(s, NULL), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_scene_set_arg(s, "L=5e-3"), LCEBEAM_OK);
    /* the discretization a run takes, and the warning of a coarse dt set by hand */
    ck_assert_int_eq(lcebeam_scene_discretization(s, d, sizeof d), 0);
    ck_assert_str_eq(d, "n_z 6 kept (needs 4: h/d = 1.25); n_s 6 kept (needs 4: order 4, turning ~1.2 rad); "
                        "dt 0.05 s kept (needs <= 0.097 s: cis kinetics: Gamma J = 0.4 /s, 1/tau = 0.0001 /s)");
    ck_assert_int_eq(lcebeam_scene_set_arg(s, "dt=2"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_discretization(s, d, sizeof d), 1);
    ck_assert_ptr_nonnull(strstr(d, "dt 2 s as set on the command line (needs <= 0.097 s"));
    ck_assert_str_eq(lcebeam_scene_warning(s, 0), "dt = 2 s is coarse for the cis kinetics (Gamma J = 0.4 /s, "
                     "decay = on): expect up to ~2e-02 L on the tip (tol = 0.0001); set dt <= 0.097 s");
    ck_assert_ptr_null(lcebeam_scene_warning(s, 1));
    ck_assert_int_eq(lcebeam_scene_discretization(NULL, d, sizeof d), LCEBEAM_EARG);
    lcebeam_scene_free(def);
    lcebeam_scene_free(s);
}
END_TEST

START_TEST(run_bend_as_the_cli)
{
    cli("bend", (const char *const[]){"run", "data/bend.scene", NULL});
    char err[1024], buf[256];
    lcebeam_scene *sc = builtin("bend");
    lcebeam_run *run = NULL;
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    lcebeam_scene_free(sc);   /* the run has its copy */
    long rows = 0;
    ck_assert_int_eq(lcebeam_run_set_row_fn(run, rows_count, &rows), LCEBEAM_OK);
    ck_assert_double_eq(lcebeam_run_time(run), 0);
    ck_assert_double_eq(lcebeam_run_t_end(run), 30);
    /* advance in pieces: the tip at 3 s (an output time, reached exactly) */
    ck_assert_int_eq(lcebeam_run_advance(run, 3.0), LCEBEAM_OK);
    ck_assert_double_eq(lcebeam_run_time(run), 3.0);
    ck_assert(!lcebeam_run_done(run));
    ck_assert_int_eq(lcebeam_run_advance(run, 7.01), LCEBEAM_OK);
    ck_assert_double_ge(lcebeam_run_time(run), 7.01);
    ck_assert_int_eq(lcebeam_run_solve(run), LCEBEAM_OK);
    ck_assert(lcebeam_run_done(run));
    ck_assert_int_eq(lcebeam_run_status(run), LCEBEAM_OK);
    ck_assert_int_eq(rows, lcebeam_run_nrows(run));
    same_history(run, "bend");   /* the pieces took the very steps of the whole run */
    /* asked twice */
    ck_assert_int_eq(lcebeam_run_solve(run), LCEBEAM_ESTATE);
    ck_assert_ptr_nonnull(strstr(lcebeam_run_errmsg(run), "the run has ended"));
    ck_assert_int_eq(lcebeam_run_advance(run, 40), LCEBEAM_ESTATE);
    ck_assert_int_eq(lcebeam_run_set_output(run, tmp, 1), LCEBEAM_ESTATE);
    /* columns: copy, unknown */
    double tip[1024];
    long n;
    ck_assert_int_eq(lcebeam_run_copy_column(run, "tip_y", tip, 1024, &n), LCEBEAM_OK);
    ck_assert_int_eq(n, lcebeam_run_nrows(run));
    ck_assert_int_eq(lcebeam_run_copy_column(run, "tip_y", tip, 3, &n), LCEBEAM_OK);
    ck_assert_int_eq(n, 3);
    ck_assert_ptr_null(lcebeam_run_column(run, "tipy", &n));
    ck_assert_int_eq(n, 0);
    ck_assert_str_eq(lcebeam_run_errmsg(run), "no history column 'tipy'");
    ck_assert_int_eq(lcebeam_run_copy_column(run, "tipy", tip, 1024, &n), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_copy_column(run, "t", NULL, 1024, &n), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_column_index(run, "tip_x"), 1);
    ck_assert_int_eq(lcebeam_run_column_index(run, "nope"), -1);
    ck_assert_ptr_null(lcebeam_run_column_name(run, -1));
    /* the summary: the solver's lines of summary.tsv, by name; the statistics */
    char dir[PATH_MAX + 64];
    snprintf(dir, sizeof dir, "%s/bend/summary.tsv", tmp);
    size_t len;
    char *cli_sum = read_all(dir, &len);
    ck_assert_ptr_nonnull(cli_sum);
    const char *names[] = {"steps", "rejected_steps", "split_iters", "newton_iters", "rod_method", "t_reached",
                           "discretization_chosen", "status", "J"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        char line[512];
        ck_assert_int_eq(lcebeam_run_summary_get(run, names[i], buf, sizeof buf), LCEBEAM_OK);
        snprintf(line, sizeof line, "\n%s\t%s\n", names[i], buf);
        ck_assert_msg(strstr(cli_sum, line), "summary %s: '%s' not in the command line's summary.tsv", names[i], buf);
    }
    free(cli_sum);
    lcebeam_stats st;
    ck_assert_int_eq(lcebeam_run_get_stats(run, &st), LCEBEAM_OK);
    ck_assert_double_eq(lcebeam_run_summary_real(run, "steps"), (double)st.steps);
    ck_assert_double_eq(lcebeam_run_summary_real(run, "t_reached"), 30);
    ck_assert(isnan(lcebeam_run_summary_real(run, "rod_method")));   /* not a number */
    ck_assert(isnan(lcebeam_run_summary_real(run, "nope")));
    ck_assert_int_eq(lcebeam_run_summary_get(run, "nope", buf, sizeof buf), LCEBEAM_EARG);
    ck_assert_int_gt(lcebeam_run_summary(run, NULL, 0), 1000);
    ck_assert_int_eq(lcebeam_run_nwarnings(run), 0);
    ck_assert_ptr_null(lcebeam_run_warning(run, 0));
    lcebeam_run_free(run);
    /* NULL handles */
    ck_assert_int_eq(lcebeam_run_solve(NULL), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_advance(NULL, 1), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_set_row_fn(NULL, NULL, NULL), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_set_progress_fn(NULL, NULL, NULL), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_set_output(NULL, tmp, 0), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_get_stats(NULL, &st), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_summary(NULL, buf, sizeof buf), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_run_copy_column(NULL, "t", tip, 10, &n), LCEBEAM_EARG);
    ck_assert_ptr_null(lcebeam_run_column(NULL, "t", &n));
    ck_assert(isnan(lcebeam_run_time(NULL)));
    ck_assert_int_eq(lcebeam_run_nrows(NULL), 0);
    ck_assert_int_eq(lcebeam_run_nwarnings(NULL), 0);
    lcebeam_run_cancel(NULL);
    lcebeam_run_free(NULL);
}
END_TEST

START_TEST(run_cancel_and_folder)
{
    char err[1024], dir[PATH_MAX + 64];
    lcebeam_scene *sc = builtin("bend");
    lcebeam_run *run = NULL;
    /* a callback's non-zero return: the run ends before the next step, its rows whole */
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    long rows = 0;
    lcebeam_run_set_row_fn(run, rows_seen, &rows);
    ck_assert_int_eq(lcebeam_run_solve(run), LCEBEAM_EINTR);
    ck_assert_int_eq(rows, 5);
    ck_assert_int_eq(lcebeam_run_nrows(run), 5);
    ck_assert(lcebeam_run_done(run));
    ck_assert_int_eq(lcebeam_run_status(run), LCEBEAM_EINTR);
    ck_assert_ptr_nonnull(strstr(lcebeam_run_errmsg(run), "interrupted at t = "));
    ck_assert_int_eq(lcebeam_run_solve(run), LCEBEAM_ESTATE);
    lcebeam_run_free(run);
    /* cancel before the first step */
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    lcebeam_run_cancel(run);
    ck_assert_int_eq(lcebeam_run_solve(run), LCEBEAM_EINTR);
    ck_assert_int_eq(lcebeam_run_nrows(run), 1);   /* the row of t = 0 */
    lcebeam_run_free(run);
    /* the run folder, optional: the same files as `lcebeam run` */
    cli("bend", (const char *const[]){"run", "data/bend.scene", NULL});
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    snprintf(dir, sizeof dir, "%s/api", tmp);
    ck_assert_int_eq(lcebeam_run_set_output(run, dir, 0), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_run_set_output(run, dir, 0), LCEBEAM_ESTATE);
    ck_assert_int_eq(lcebeam_run_advance(run, 3.0), LCEBEAM_OK);    /* in pieces: the tables stay open */
    ck_assert_int_eq(lcebeam_run_advance(run, 12.5), LCEBEAM_OK);
    ck_assert(exists(dir, "history.partial.tsv"));
    ck_assert_int_eq(lcebeam_run_solve(run), LCEBEAM_OK);
    for (const char *const *f = (const char *const[]){"history.tsv", "shapes.tsv", "profiles.tsv", "summary.tsv", NULL};
         *f; f++)
        ck_assert_msg(exists(dir, *f), "%s missing", *f);
    same_history(run, "api");
    same_history(run, "bend");
    lcebeam_run_free(run);
    /* a folder with a complete run and no force: the command line's refusal */
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_run_set_output(run, dir, 0), LCEBEAM_EEXIST);
    ck_assert_ptr_nonnull(strstr(lcebeam_run_errmsg(run), dir));
    ck_assert_int_eq(lcebeam_run_set_output(run, dir, 1), LCEBEAM_OK);
    lcebeam_run_free(run);   /* freed before it ran: the folder's lock released, nothing committed */
    ck_assert(exists(dir, "summary.tsv"));
    char dir2[PATH_MAX + 64];
    snprintf(dir2, sizeof dir2, "%s/paused", tmp);
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_run_set_output(run, dir2, 0), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_run_advance(run, 1.0), LCEBEAM_OK);
    lcebeam_run_free(run);   /* freed while paused: the partial tables closed, nothing committed */
    ck_assert(exists(dir2, "history.partial.tsv"));
    ck_assert(!exists(dir2, "summary.tsv"));
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_run_set_output(run, dir, 1), LCEBEAM_OK);
    lcebeam_run_free(run);
    lcebeam_scene_free(sc);
}
END_TEST

/* ---- two runs at once ------------------------------------------------------------------ */

typedef struct {
    const char *scene;
    const char *t_end;
    lcebeam_run *run;
    int rc;
} job;

static void *job_main(void *arg)
{
    job *j = arg;
    char err[512];
    lcebeam_scene *sc = NULL;
    j->rc = lcebeam_scene_load_builtin(j->scene, &sc, err, sizeof err);
    if (j->rc == LCEBEAM_OK && j->t_end) j->rc = lcebeam_scene_set(sc, "t_end", j->t_end);
    if (j->rc == LCEBEAM_OK) j->rc = lcebeam_run_new(sc, &j->run, err, sizeof err);
    if (j->rc == LCEBEAM_OK) j->rc = lcebeam_run_solve(j->run);
    lcebeam_scene_free(sc);
    return NULL;
}

static void same_bits(lcebeam_run *a, lcebeam_run *b)
{
    ck_assert_int_eq(lcebeam_run_nrows(a), lcebeam_run_nrows(b));
    for (int j = 0; j < lcebeam_run_ncols(a); j++) {
        long n;
        const char *name = lcebeam_run_column_name(a, j);
        const double *x = lcebeam_run_column(a, name, &n), *y = lcebeam_run_column(b, name, &n);
        ck_assert_msg(!memcmp(x, y, (size_t)n * sizeof *x), "column %s differs", name);
    }
}

START_TEST(two_runs_in_two_threads)
{
    /* a dynamic run (oscill) and a quasi-static one (bend), and oscill twice: serial,
     * then at once */
    job serial[3] = {{"oscill", "0.3", NULL, 0}, {"bend", NULL, NULL, 0}, {"oscill", "0.3", NULL, 0}};
    job par[3] = {{"oscill", "0.3", NULL, 0}, {"bend", NULL, NULL, 0}, {"oscill", "0.3", NULL, 0}};
    for (int i = 0; i < 3; i++) job_main(&serial[i]);
    pthread_t th[3];
    for (int i = 0; i < 3; i++) ck_assert_int_eq(pthread_create(&th[i], NULL, job_main, &par[i]), 0);
    for (int i = 0; i < 3; i++) ck_assert_int_eq(pthread_join(th[i], NULL), 0);
    for (int i = 0; i < 3; i++) {
        ck_assert_int_eq(serial[i].rc, LCEBEAM_OK);
        ck_assert_int_eq(par[i].rc, LCEBEAM_OK);
        ck_assert_int_gt(lcebeam_run_nrows(par[i].run), 300);
        same_bits(serial[i].run, par[i].run);
    }
    same_bits(par[0].run, par[2].run);
    for (int i = 0; i < 3; i++) {
        lcebeam_run_free(serial[i].run);
        lcebeam_run_free(par[i].run);
    }
}
END_TEST

/* ---- stability ------------------------------------------------------------------------- */

START_TEST(stability_as_the_cli)
{
    cli("stab", (const char *const[]){"stability", "data/oscill_sustained.scene", NULL});
    char err[1024], dir[PATH_MAX + 64];
    lcebeam_scene *sc = builtin("oscill_sustained");
    lcebeam_stability *st = NULL;
    ck_assert_int_eq(lcebeam_stability_new(sc, &st, err, sizeof err), LCEBEAM_OK);
    snprintf(dir, sizeof dir, "%s/stab", tmp);
    read_table(dir, "stability", &tab);
    ck_assert_int_eq(lcebeam_stability_nmodes(st), tab.n);
    lcebeam_mode m;
    for (int k = 0; k < tab.n; k++) {
        ck_assert_int_eq(lcebeam_stability_mode(st, k, &m), LCEBEAM_OK);
        ck_assert_double_eq(m.sigma, tab.v[k][table_col(&tab, "sigma")]);
        ck_assert_double_eq(m.freq_Hz, tab.v[k][table_col(&tab, "freq")]);
        ck_assert_int_eq(m.rod_mode, (int)tab.v[k][table_col(&tab, "rod_mode")]);
        ck_assert_double_eq(m.share_rod, tab.v[k][table_col(&tab, "share_rod")]);
    }
    ck_assert_int_eq(lcebeam_stability_mode(st, tab.n, &m), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_stability_mode(st, -1, &m), LCEBEAM_EARG);
    lcebeam_steady ss;
    ck_assert_int_eq(lcebeam_stability_steady(st, &ss), LCEBEAM_OK);
    ck_assert_str_eq(ss.steady_method, "newton");
    ck_assert_double_eq(ss.tip_x, tab.v[0][table_col(&tab, "tip_x")]);
    ck_assert_int_gt(ss.n_reduced, 0);
    int nw;
    ck_assert_ptr_nonnull(lcebeam_stability_rod_omega(st, &nw));
    ck_assert_int_gt(nw, 2);
    lcebeam_stability_free(st);
    /* --find J: the critical value and frequency of summary.tsv */
    cli("find", (const char *const[]){"stability", "data/oscill_sustained.scene", "--find", "J=10:1e5", NULL});
    snprintf(dir, sizeof dir, "%s/find/summary.tsv", tmp);
    size_t len;
    char *sum = read_all(dir, &len);
    ck_assert_ptr_nonnull(sum);
    double crit = strtod(strstr(sum, "\ncritical_J\t") + 12, NULL);
    double freq = strtod(strstr(sum, "\ncritical_freq_Hz\t") + 18, NULL);
    double fine = strtod(strstr(sum, "\ncritical_J_fine\t") + 17, NULL);
    double coarse = strtod(strstr(sum, "\ncritical_J_coarse\t") + 19, NULL);
    double ffine = strtod(strstr(sum, "\ncritical_freq_Hz_fine\t") + 23, NULL);
    double err_J = strtod(strstr(sum, "\ncritical_J_err\t") + 16, NULL);
    free(sum);
    lcebeam_find *f = NULL;
    ck_assert_int_eq(lcebeam_find_new(sc, "J", 10, 1e5, 0, 0, &f, err, sizeof err), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_find_ncrossings(f), 1);
    lcebeam_crossing c;
    ck_assert_int_eq(lcebeam_find_crossing(f, 0, &c), LCEBEAM_OK);
    /* summary.tsv prints the value to the digits its error supports, _fine and _coarse
     * whole: those are the same doubles, the value within the printed rounding */
    ck_assert_double_eq(c.fine, fine);
    ck_assert_double_eq(c.coarse, coarse);
    ck_assert_double_eq(c.freq_fine, ffine);
    ck_assert(c.n_s > c.n_s_coarse && c.n_s_coarse > 0);
    ck_assert(isfinite(c.err) && c.err > 0 && c.err < 1e-3 * c.value);
    ck_assert_msg(fabs(c.err - err_J) <= 0.5 * err_J, "err %g, summary %g", c.err, err_J);
    ck_assert_msg(fabs(c.value - crit) <= c.err, "value %.17g, summary %.17g +- %g", c.value, crit, c.err);
    ck_assert_msg(fabs(c.freq_Hz - freq) <= fmax(c.freq_err, 1e-12 * freq), "freq %.17g, summary %.17g", c.freq_Hz, freq);
    ck_assert_double_eq_tol(c.value, fine + (fine - coarse) / ((double)c.n_s * c.n_s / ((double)c.n_s_coarse * c.n_s_coarse) - 1.0),
                            1e-9 * c.value);
    ck_assert_int_eq(c.direction, 1);
    ck_assert_int_eq(c.refined, 1);
    ck_assert_int_eq(lcebeam_find_crossing(f, 1, &c), LCEBEAM_EARG);
    ck_assert_int_ge(lcebeam_find_npath(f), 3);
    lcebeam_path_point pt;
    ck_assert_int_eq(lcebeam_find_path(f, 0, &pt), LCEBEAM_OK);
    ck_assert_double_eq(pt.value, 10);
    ck_assert_int_eq(lcebeam_find_path(f, lcebeam_find_npath(f), &pt), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_find_nskipped(f), 0);
    ck_assert_str_eq(lcebeam_find_note(f), "");
    lcebeam_find_free(f);
    /* bad input: the command line's messages, no handle */
    f = NULL;
    ck_assert_int_eq(lcebeam_find_new(sc, "J", 3, 1, 0, 0, &f, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_null(f);
    ck_assert_ptr_nonnull(strstr(err, "needs LO < HI"));
    ck_assert_int_eq(lcebeam_find_new(sc, "n_s", 8, 16, 0, 0, &f, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_nonnull(strstr(err, "real-valued"));
    ck_assert_int_eq(lcebeam_find_new(sc, "J", 10, 100, 0, 2, &f, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_nonnull(strstr(err, "--points"));
    ck_assert_int_eq(lcebeam_find_new(NULL, "J", 10, 100, 0, 0, &f, err, sizeof err), LCEBEAM_EARG);
    lcebeam_scene_free(sc);
    sc = builtin("bend");   /* quasi-static: the analysis does not apply */
    ck_assert_int_eq(lcebeam_stability_new(sc, &st, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_ptr_null(st);
    ck_assert_ptr_nonnull(strstr(err, "inertia"));
    lcebeam_scene_free(sc);
    ck_assert_int_eq(lcebeam_stability_new(NULL, &st, err, sizeof err), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_stability_nmodes(NULL), 0);
    ck_assert_int_eq(lcebeam_stability_mode(NULL, 0, &m), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_stability_steady(NULL, &ss), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_find_ncrossings(NULL), 0);
    lcebeam_stability_free(NULL);
    lcebeam_find_free(NULL);
}
END_TEST

/* The synthetic data of the fit cases: a run of bend to t = 3 s, tip_y and T_max every
 * 0.2 s, each offset by a fixed +-sigma (no random numbers: the same bits every time),
 * sigma_ columns given.  Into buf (len bytes). */
static void fit_data_text(char *buf, size_t len)
{
    lcebeam_scene *sc = builtin("bend");
    ck_assert_int_eq(lcebeam_scene_set(sc, "t_end", "3"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_set(sc, "dt_shape", "0"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_set(sc, "dt_out", "0.2"), LCEBEAM_OK);
    lcebeam_run *run = NULL;
    char err[1024];
    ck_assert_int_eq(lcebeam_run_new(sc, &run, err, sizeof err), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_run_solve(run), LCEBEAM_OK);
    long n;
    const double *t = lcebeam_run_column(run, "t", &n);
    const double *y = lcebeam_run_column(run, "tip_y", NULL), *T = lcebeam_run_column(run, "T_max", NULL);
    ck_assert_int_ge(n, 15);
    size_t o = (size_t)snprintf(buf, len, "# t tip_y sigma_tip_y T_max sigma_T_max\n");
    for (long i = 0; i < n && o < len; i++)
        o += (size_t)snprintf(buf + o, len - o, "%.17g %.17g 2e-7 %.17g 0.02\n", t[i], y[i] + (i % 2 ? 2e-7 : -2e-7),
                              T[i] + (i % 3 ? 0.02 : -0.02));
    ck_assert(o < len);
    lcebeam_run_free(run);
    lcebeam_scene_free(sc);
}

/* The same bits: x and y equal, or both NaN. */
static int bits_eq(double x, double y) { return (isnan(x) && isnan(y)) || !memcmp(&x, &y, sizeof x); }

START_TEST(fit_as_the_cli)
{
    static char text[1 << 14];
    char path[PATH_MAX + 64], dir[PATH_MAX + 64], err[1024];
    fit_data_text(text, sizeof text);
    snprintf(path, sizeof path, "%s/fit_data.tsv", tmp);
    FILE *fp = fopen(path, "w");
    ck_assert_ptr_nonnull(fp);
    fputs(text, fp);
    fclose(fp);
    /* from zeta 20 % off its truth, with the data's noise given */
    cli("fit", (const char *const[]){"fit", "data/bend.scene", "--set", "t_end=3", "--set", "dt_shape=0", "--set",
                                     "zeta=150000", "--data", path, "--fit", "zeta,C_th", NULL});
    lcebeam_scene *sc = builtin("bend");
    ck_assert_int_eq(lcebeam_scene_set(sc, "t_end", "3"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_set(sc, "dt_shape", "0"), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_set(sc, "zeta", "150000"), LCEBEAM_OK);
    /* the data as a path and as text: the same fit */
    lcebeam_fit *f = NULL, *g = NULL;
    ck_assert_int_eq(lcebeam_fit_new(sc, path, 1, "zeta,C_th", 1, 0, &f, err, sizeof err), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_fit_new(sc, text, 0, "zeta,C_th", 2, 0, &g, err, sizeof err), LCEBEAM_OK);
    snprintf(dir, sizeof dir, "%s/fit", tmp);
    read_table(dir, "fit", &tab);
    ck_assert_int_eq(lcebeam_fit_nkeys(f), 2);
    ck_assert_int_eq(tab.n, 2);
    static const char *const KCOL[] = {"start", "value", "stderr", "lo95", "hi95"};
    lcebeam_fit_key kr, kg;
    for (int k = 0; k < 2; k++) {
        ck_assert_int_eq(lcebeam_fit_param(f, k, &kr), LCEBEAM_OK);
        ck_assert_int_eq(lcebeam_fit_param(g, k, &kg), LCEBEAM_OK);
        ck_assert_str_eq(kr.name, k ? "C_th" : "zeta");
        const double v[] = {kr.start, kr.value, kr.se, kr.lo95, kr.hi95}, w[] = {kg.start, kg.value, kg.se, kg.lo95, kg.hi95};
        for (int j = 0; j < 5; j++) {
            double c = tab.v[k][table_col(&tab, KCOL[j])];
            ck_assert_msg(bits_eq(v[j], c), "%s %s: %.17g (API) != %.17g (fit.tsv)", kr.name, KCOL[j], v[j], c);
            ck_assert_msg(bits_eq(v[j], w[j]), "%s %s: %.17g (path) != %.17g (text, 2 jobs)", kr.name, KCOL[j], v[j], w[j]);
        }
        ck_assert(isfinite(kr.se) && kr.se > 0 && kr.lo95 < kr.value && kr.value < kr.hi95);
    }
    ck_assert_double_eq(kr.start, 3e-4);
    ck_assert_int_eq(lcebeam_fit_param(f, 2, &kr), LCEBEAM_EARG);
    /* the truth (zeta = 1.25e5, C_th = 3e-4) inside the intervals; the start (1.5e5) not */
    ck_assert_int_eq(lcebeam_fit_param(f, 0, &kr), LCEBEAM_OK);
    ck_assert_msg(kr.lo95 < 1.25e5 && 1.25e5 < kr.hi95 && kr.hi95 < 1.5e5, "zeta [%g, %g]", kr.lo95, kr.hi95);
    ck_assert_int_eq(lcebeam_fit_param(f, 1, &kr), LCEBEAM_OK);
    ck_assert_msg(kr.lo95 < 3e-4 && 3e-4 < kr.hi95, "C_th [%g, %g]", kr.lo95, kr.hi95);
    read_table(dir, "fit_corr", &tab);
    int nk;
    const double *corr = lcebeam_fit_corr(f, &nk);
    ck_assert_int_eq(nk, 2);
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) ck_assert(bits_eq(corr[a * 2 + b], tab.v[a][1 + b]));
    ck_assert_double_eq(corr[0], 1.0);
    read_table(dir, "fit_history", &tab);
    ck_assert_int_eq(lcebeam_fit_ncols(f), tab.nc);
    ck_assert_int_eq((int)lcebeam_fit_nrows(f), tab.n);
    for (int j = 0; j < tab.nc; j++) {
        ck_assert_str_eq(lcebeam_fit_column_name(f, j), tab.name[j]);
        long n;
        const double *c = lcebeam_fit_column(f, tab.name[j], &n);
        ck_assert_int_eq(n, tab.n);
        for (int i = 0; i < tab.n; i++)
            ck_assert_msg(bits_eq(c[i], tab.v[i][j]), "fit_history %s row %d: %.17g != %.17g", tab.name[j], i, c[i], tab.v[i][j]);
    }
    ck_assert_ptr_null(lcebeam_fit_column(f, "tip_x_model", NULL));
    ck_assert_ptr_null(lcebeam_fit_column_name(f, tab.nc));
    /* summary.tsv's chi2, dof, runs, status, warnings */
    snprintf(dir, sizeof dir, "%s/fit/summary.tsv", tmp);
    size_t len;
    char *sum = read_all(dir, &len);
    ck_assert_ptr_nonnull(sum);
    ck_assert(bits_eq(lcebeam_fit_chi2(f), strtod(strstr(sum, "\nfit_chi2\t") + 10, NULL)));
    ck_assert_int_eq(lcebeam_fit_dof(f), atoi(strstr(sum, "\nfit_dof\t") + 9));
    ck_assert_int_eq(lcebeam_fit_nobs(f), atoi(strstr(sum, "\nfit_nobs\t") + 10));
    ck_assert_int_eq(lcebeam_fit_runs(f), atoi(strstr(sum, "\nfit_runs\t") + 10));
    ck_assert_int_eq(lcebeam_fit_iters(f), atoi(strstr(sum, "\nfit_iters\t") + 11));
    ck_assert_int_eq(lcebeam_fit_dof(f), lcebeam_fit_nobs(f) - 2);
    ck_assert_str_eq(lcebeam_fit_status(f), "converged");
    ck_assert_ptr_nonnull(strstr(sum, "\nfit_status\tconverged\n"));
    for (int i = 0; i < lcebeam_fit_nwarnings(f); i++) ck_assert_ptr_nonnull(strstr(sum, lcebeam_fit_warning(f, i)));
    if (!lcebeam_fit_nwarnings(f)) ck_assert_ptr_nonnull(strstr(sum, "\nwarnings\tnone\n"));
    ck_assert_ptr_null(lcebeam_fit_warning(f, lcebeam_fit_nwarnings(f)));
    free(sum);
    lcebeam_fit_free(f);
    lcebeam_fit_free(g);
    /* bad input: the command line's message (stderr after "lcebeam: "), no handle */
    static const struct { const char *data, *keys; int rc; } BAD[] = {
        {"# t tip_q\n0 1\n1 2\n2 3\n", "zeta", LCEBEAM_EPARSE},    /* not a column */
        {"# t tip_y\n0 0\n1 1e-4\n2 2e-4\n", "bc", LCEBEAM_EPARSE}, /* a word key */
        {"# t tip_y\n0 0\n1 1e-4\n2 2e-4\n", "n_s", LCEBEAM_EPARSE}, /* discretization */
        {"# t tip_y\n0 0\n", "zeta,C_th", LCEBEAM_EPARSE},          /* too few values */
    };
    for (size_t b = 0; b < sizeof BAD / sizeof *BAD; b++) {
        snprintf(path, sizeof path, "%s/bad%zu.tsv", tmp, b);
        fp = fopen(path, "w");
        ck_assert_ptr_nonnull(fp);
        fputs(BAD[b].data, fp);
        fclose(fp);
        char o[PATH_MAX + 64], e[PATH_MAX + 64];
        snprintf(o, sizeof o, "%s/bad.out", tmp);
        snprintf(e, sizeof e, "%s/bad.err", tmp);
        const char *a[] = {"fit", "data/bend.scene", "--set", "t_end=3", "--set", "dt_shape=0", "--set", "zeta=150000",
                           "--data", path, "--fit", BAD[b].keys, NULL};
        ck_assert_int_eq(bin_wait(bin_spawn(bin, root, a, o, e)), 2);
        char *msg = read_all(e, &len);
        ck_assert_ptr_nonnull(msg);
        char *nl = strchr(msg, '\n');
        if (nl) *nl = '\0';
        f = (lcebeam_fit *)&f;   /* made NULL by the call */
        ck_assert_int_eq(lcebeam_fit_new(sc, path, 1, BAD[b].keys, 1, 0, &f, err, sizeof err), BAD[b].rc);
        ck_assert_ptr_null(f);
        ck_assert_msg(!strncmp(msg, "lcebeam: ", 9) && !strcmp(msg + 9, err), "case %zu: API '%s', CLI '%s'", b, err, msg);
        free(msg);
    }
    ck_assert_int_eq(lcebeam_fit_new(sc, "/nonexistent/d.tsv", 1, "zeta", 1, 0, &f, err, sizeof err), LCEBEAM_EIO);
    ck_assert_ptr_nonnull(strstr(err, "/nonexistent/d.tsv: cannot open"));
    ck_assert_int_eq(lcebeam_fit_new(sc, "# t tip_q\n0 1\n", 0, "zeta", 1, 0, &f, err, sizeof err), LCEBEAM_EPARSE);
    ck_assert_msg(!strncmp(err, "data:", 5) && strstr(err, "tip_q"), "%s", err);
    ck_assert_int_eq(lcebeam_fit_new(NULL, text, 0, "zeta", 1, 0, &f, err, sizeof err), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_fit_new(sc, NULL, 0, "zeta", 1, 0, &f, err, sizeof err), LCEBEAM_EARG);
    ck_assert_int_eq(lcebeam_fit_new(sc, text, 0, "zeta", 1, 0, NULL, err, sizeof err), LCEBEAM_EARG);
    lcebeam_scene_free(sc);
    ck_assert_int_eq(lcebeam_fit_nkeys(NULL), 0);
    ck_assert(isnan(lcebeam_fit_chi2(NULL)));
    ck_assert_ptr_null(lcebeam_fit_status(NULL));
    ck_assert_ptr_null(lcebeam_fit_corr(NULL, &nk));
    ck_assert_int_eq(nk, 0);
    ck_assert_int_eq(lcebeam_fit_param(NULL, 0, &kr), LCEBEAM_EARG);
    lcebeam_fit_free(NULL);
}
END_TEST

int main(void)
{
    /* "calls": the library alone (valgrind-clean: CK_RUN_CASE=calls); "cli": against the
     * program's files (a native subprocess: under valgrind OpenBLAS takes other kernels,
     * and the last bits of the eigenvalues differ) */
    Suite *su = suite_create("api");
    TCase *tc = tcase_create("calls"), *tcli = tcase_create("cli");
    TCase *both[] = {tc, tcli};
    for (int i = 0; i < 2; i++) {
        tcase_add_checked_fixture(both[i], setup, teardown);
        tcase_set_timeout(both[i], 120);
        suite_add_tcase(su, both[i]);
    }
    tcase_add_test(tc, version_and_codes);
    tcase_add_test(tc, keys_and_builtin_scenes);
    tcase_add_test(tc, scene_calls);
    tcase_add_test(tc, scene_calls_of_the_cli);
    tcase_add_test(tc, two_runs_in_two_threads);
    tcase_add_test(tcli, run_bend_as_the_cli);
    tcase_add_test(tcli, run_cancel_and_folder);
    tcase_add_test(tcli, stability_as_the_cli);
    tcase_add_test(tcli, fit_as_the_cli);
    return check_run(su);
}
