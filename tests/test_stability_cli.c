/* test_stability_cli.c -- `lcebeam stability` through the binary ($LCE_BIN): where the
 * analysis does not apply it says why in one line naming the key and exits 2 with no
 * folder made; bad options exit 2; a good scene writes stability.tsv (sigma, freq, ...)
 * and summary.tsv (provenance, parameters, the leading eigenvalue; with --find the
 * critical value and the onset frequency) in a committed run folder. */
#include <check.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "util_check.h"
#include "util_scene.h"

static char bin[PATH_MAX], root[PATH_MAX], tmp[PATH_MAX];

static void setup(void) { bin_setup(bin, root, tmp, "stability_cli"); }
static void teardown(void) { bin_teardown(tmp); }

typedef struct {
    int status;
    char *err;
} result;

static const char *scene_arg = "data/oscill.scene";

/* The program with args (stability SCENE first: scene_arg) and --out tmp/out. */
static result run_stab(const char *const *args)
{
    static int seq;
    const char *argv[32];
    char out[PATH_MAX + 8], po[PATH_MAX + 32], pe[PATH_MAX + 32];
    int n = 0;
    argv[n++] = "stability";
    argv[n++] = scene_arg;
    for (int i = 0; args[i] && n < 28; i++) argv[n++] = args[i];
    snprintf(out, sizeof out, "%s/out", tmp);
    argv[n++] = "--out";
    argv[n++] = out;
    argv[n] = NULL;
    snprintf(po, sizeof po, "%s/stdout.%d", tmp, seq);
    snprintf(pe, sizeof pe, "%s/stderr.%d", tmp, seq++);
    result r;
    r.status = bin_wait(bin_spawn(bin, root, argv, po, pe));
    size_t len;
    r.err = read_all(pe, &len);
    ck_assert_ptr_nonnull(r.err);
    return r;
}

static int out_exists(void)
{
    char path[PATH_MAX + 8];
    struct stat sb;
    snprintf(path, sizeof path, "%s/out", tmp);
    return stat(path, &sb) == 0;
}

START_TEST(test_refusals)
{
    static const struct { const char *args[12]; const char *want; } bad[] = {
        {{NULL}, "key 'decay'"},   /* oscill: decay = off */
        {{"--set", "decay=on", "--set", "pulse_on=0.2", "--set", "pulse_off=1", NULL}, "key 'pulse_off'"},
        {{"--set", "decay=on", "--set", "inertia=off", NULL}, "key 'inertia'"},
        {{"--set", "decay=on", "--set", "tip_force_x=-1e-8", NULL}, "key 'alpha'"},   /* grazing, loaded */
        {{"--set", "decay=on", "--set", "alpha=1.2", "--find", "J=100", NULL}, "--find"},
        {{"--set", "decay=on", "--set", "alpha=1.2", "--find", "J=3:1", NULL}, "LO < HI"},
        {{"--set", "decay=on", "--set", "alpha=1.2", "--find", "n_s=8:16", NULL}, "real-valued"},
        {{"--set", "decay=on", "--set", "alpha=1.2", "--find", "J=-5:100", NULL}, "key 'J'"},
        {{"--set", "decay=on", "--set", "alpha=1.2", "--find-all", NULL}, "--find-all needs"},
        {{"--set", "decay=on", "--set", "alpha=1.2", "--points", "2", NULL}, "--points"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        result r = run_stab(bad[k].args);
        const char *nl = strchr(r.err, '\n');
        ck_assert_msg(r.status == 2, "case %zu: exit %d (%s)", k, r.status, r.err);
        ck_assert_msg(!strncmp(r.err, "lcebeam: ", 9) && nl && nl[1] == '\0', "case %zu: not one line: [%s]", k,
                      r.err);
        ck_assert_msg(strstr(r.err, bad[k].want), "case %zu: [%s] lacks [%s]", k, r.err, bad[k].want);
        ck_assert_msg(!out_exists(), "case %zu: a refusal made the output folder", k);
        if (k < 4) fprintf(stderr, "%s", r.err);
        free(r.err);
    }
}
END_TEST

/* The value of key in the file's "key\tvalue" lines (static), or NULL. */
static const char *value(const char *file, const char *key)
{
    static char v[4096];
    char path[PATH_MAX + 32], *txt;
    size_t n;
    snprintf(path, sizeof path, "%s/out/%s", tmp, file);
    ck_assert_ptr_nonnull(txt = read_all(path, &n));
    const size_t kl = strlen(key);
    for (char *l = txt; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL)
        if (!strncmp(l, key, kl) && l[kl] == '\t') {
            size_t m = strcspn(l + kl + 1, "\n");
            snprintf(v, sizeof v, "%.*s", (int)m, l + kl + 1);
            free(txt);
            return v;
        }
    free(txt);
    return NULL;
}

START_TEST(test_analysis_and_find)
{
    /* on 16 elements, the mesh docs/stability.md's numbers are measured on (oscill ships 20) */
    const char *set[] = {"--set", "n_s=16", "--set", "mesh_grade=10", "--set", "decay=on", "--set", "tau=1", "--set", "damping=0.5", "--set", "alpha=1.2",
                         "--set", "J=1000", NULL};
    result r = run_stab(set);
    ck_assert_msg(r.status == 0, "exit %d: %s", r.status, r.err);
    free(r.err);
    char path[PATH_MAX + 32], *txt;
    size_t n;
    snprintf(path, sizeof path, "%s/out/stability.tsv", tmp);
    ck_assert_ptr_nonnull(txt = read_all(path, &n));
    ck_assert_msg(!strncmp(txt, "# sigma\tfreq\trod_mode\t", 22), "header [%.60s]", txt);
    free(txt);
    ck_assert_str_eq(value("summary.tsv", "status"), "complete");
    ck_assert_str_eq(value("summary.tsv", "stable"), "no");
    ck_assert_str_eq(value("summary.tsv", "steady_method"), "newton");
    ck_assert_ptr_nonnull(value("summary.tsv", "run_id"));
    const double f = atof(value("summary.tsv", "leading_freq_Hz"));
    ck_assert_double_lt(fabs(f - 18.7156), 1e-3);
    /* --find: the critical J and its frequency */
    const char *fnd[] = {"--set", "n_s=16", "--set", "mesh_grade=10", "--set", "decay=on", "--set", "tau=1", "--set", "damping=0.5", "--set", "alpha=1.2",
                         "--find", "J=100:1e5", "--force", NULL};
    r = run_stab(fnd);
    ck_assert_msg(r.status == 0, "exit %d: %s", r.status, r.err);
    fprintf(stderr, "%s", r.err);
    free(r.err);
    /* n_s and mesh_grade set: taken as given; the 16 elements' own answer is critical_J_fine
     * (critical_J: Richardson's from 16 and 8, test_stability_err) */
    const double Jc = atof(value("summary.tsv", "critical_J_fine")), fc = atof(value("summary.tsv", "critical_freq_Hz_fine"));
    fprintf(stderr, "summary.tsv: critical_J %.9g, critical_freq_Hz %.9g, crossings %s\n", Jc, fc,
            value("summary.tsv", "crossings"));
    ck_assert_double_lt(fabs(Jc - 738.3555) / 738.3555, 1e-6);
    ck_assert_double_lt(fabs(fc - 18.70676), 1e-4);
    ck_assert_str_eq(value("summary.tsv", "crossings"), "1");
    ck_assert_ptr_null(value("summary.tsv", "critical_J_2"));
}
END_TEST

/* The value and its error have the same decimals, the error at most two significant
 * digits (no digit the error does not support). */
static void check_digits(const char *key)
{
    char ek[80], v[64], e[64];
    snprintf(ek, sizeof ek, "%s_err", key);
    snprintf(v, sizeof v, "%s", value("summary.tsv", key));
    snprintf(e, sizeof e, "%s", value("summary.tsv", ek));
    const char *dv = strchr(v, '.'), *de = strchr(e, '.');
    const int decv = dv ? (int)strlen(dv + 1) : 0, dece = de ? (int)strlen(de + 1) : 0;
    ck_assert_msg(decv == dece, "%s %s +- %s: decimals differ", key, v, e);
    int sig = 0, lead = 1;
    for (const char *c = e; *c; c++) {
        if (*c == '.' || (*c == '0' && lead)) continue;
        lead = 0;
        sig++;
    }
    ck_assert_msg(sig >= 1 && sig <= 2, "%s_err %s: %d significant digits", key, e, sig);
}

/* issue 22: no refusal passed off as an answer, no message cut; an analysis redone
 * without --force; issue 21: the digits follow the error. */
START_TEST(test_refusals_whole)
{
    scene_arg = "data/oscill_sustained.scene";
    const char *tail = "taken as pi/2)";
    /* 9.6e-5 off pi/2, J from 5000: every point at grazing: exit 2, the reason whole */
    const char *none[] = {"--set", "alpha=1.5707", "--find", "J=5000:20000", NULL};
    result r = run_stab(none);
    fprintf(stderr, "%s", r.err);
    ck_assert_msg(r.status == 2, "exit %d: %s", r.status, r.err);
    ck_assert_msg(strstr(r.err, "none of the 16 points of J in [5000, 20000] could be analysed"), "%s", r.err);
    const size_t n = strlen(r.err), tl = strlen(tail);
    ck_assert_msg(n > tl + 1 && !strncmp(r.err + n - tl - 1, tail, tl), "cut: [%s]", r.err);
    ck_assert(!out_exists());
    free(r.err);
    /* alpha = 1.507: the top of the range not analysable, named in the warning and the summary */
    const char *part[] = {"--set", "alpha=1.507", "--set", "n_s=16", "--find", "J=500:20000", "--find-all", NULL};
    r = run_stab(part);
    fprintf(stderr, "%s", r.err);
    ck_assert_msg(r.status == 0, "exit %d: %s", r.status, r.err);
    ck_assert_msg(strstr(r.err, "could not be analysed (J = "), "%s", r.err);
    free(r.err);
    const char *note = value("summary.tsv", "skip_note");
    ck_assert_msg(strlen(note) > tl && !strcmp(note + strlen(note) - tl, tail), "skip_note cut: [%s]", note);
    ck_assert_msg(strstr(value("summary.tsv", "skipped_points"), "J = 5848.04"), "%s",
                  value("summary.tsv", "skipped_points"));
    check_digits("critical_J");
    check_digits("critical_freq_Hz");
    /* the same again, no --force: redone */
    char id[128];
    snprintf(id, sizeof id, "%s", value("summary.tsv", "run_id"));
    r = run_stab(part);
    ck_assert_msg(r.status == 0, "second identical analysis: exit %d: %s", r.status, r.err);
    free(r.err);
    ck_assert_str_ne(value("summary.tsv", "run_id"), id);
    /* a folder holding something else (a run's summary) is kept without --force */
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/out/summary.tsv", tmp);
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs("run_id\tsome-run\nstatus\tcomplete\n", f);
    fclose(f);
    r = run_stab(part);
    ck_assert_msg(r.status == 1, "over a run: exit %d: %s", r.status, r.err);
    free(r.err);
    ck_assert_str_eq(value("summary.tsv", "run_id"), "some-run");
    scene_arg = "data/oscill.scene";
}
END_TEST

/* --help names the default folder as the program makes it. */
START_TEST(test_help_folder)
{
    char po[PATH_MAX + 32], pe[PATH_MAX + 32];
    const char *argv[] = {"--help", NULL};
    snprintf(po, sizeof po, "%s/help.out", tmp);
    snprintf(pe, sizeof pe, "%s/help.err", tmp);
    ck_assert_int_eq(bin_wait(bin_spawn(bin, root, argv, po, pe)), 0);
    size_t n;
    char *a = read_all(po, &n), *b = read_all(pe, &n);
    ck_assert_msg((a && strstr(a, "out/NAME-HASH-stability")) || (b && strstr(b, "out/NAME-HASH-stability")),
                  "--help: [%s]", a ? a : "");
    ck_assert(!(a && strstr(a, "NAME-stability[-HASH]")));
    free(a);
    free(b);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("stability_cli");
    TCase *tc = tcase_create("cli");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_refusals);
    tcase_add_test(tc, test_analysis_and_find);
    tcase_add_test(tc, test_refusals_whole);
    tcase_add_test(tc, test_help_folder);
    suite_add_tcase(s, tc);
    return check_run(s);
}
