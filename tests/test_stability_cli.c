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

/* The program with args (stability data/oscill.scene first) and --out tmp/out. */
static result run_stab(const char *const *args)
{
    static int seq;
    const char *argv[32];
    char out[PATH_MAX + 8], po[PATH_MAX + 32], pe[PATH_MAX + 32];
    int n = 0;
    argv[n++] = "stability";
    argv[n++] = "data/oscill.scene";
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
    static char v[256];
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

int main(void)
{
    Suite *s = suite_create("stability_cli");
    TCase *tc = tcase_create("cli");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_refusals);
    tcase_add_test(tc, test_analysis_and_find);
    suite_add_tcase(s, tc);
    return check_run(s);
}
