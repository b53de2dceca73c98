/* test_output.c -- the writers: a file under its complete name is complete, or absent. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lce_error.h"
#include "output.h"

static char dir[256];

static int exists(const char *name)
{
    char path[512];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return stat(path, &st) == 0;
}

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

static const char *const COLS[] = {"t", "a", "b"};

START_TEST(table_complete_or_absent)
{
    lce_table t;
    ck_assert_int_eq(lce_table_open(&t, dir, "history", 3, COLS), LCE_OK);
    double v[3] = {0.1, 1.0 / 3.0, -2e-300};
    for (int i = 0; i < 1000; i++) lce_table_row(&t, v);
    /* while running: only the partial name exists */
    ck_assert(exists("history.partial.tsv"));
    ck_assert(!exists("history.tsv"));
    ck_assert_int_eq(lce_table_close(&t, 1), LCE_OK);
    ck_assert(exists("history.tsv"));
    ck_assert(!exists("history.partial.tsv"));
    /* header and full precision round trip */
    char path[512], line[256];
    snprintf(path, sizeof path, "%s/history.tsv", dir);
    FILE *f = fopen(path, "r");
    ck_assert_ptr_nonnull(f);
    ck_assert_ptr_nonnull(fgets(line, sizeof line, f));
    ck_assert_str_eq(line, "# t\ta\tb\n");
    double a, b, c;
    ck_assert_int_eq(fscanf(f, "%lf\t%lf\t%lf", &a, &b, &c), 3);
    ck_assert(a == v[0] && b == v[1] && c == v[2]);
    int rows = 0; /* the rest of the first row is read by the first fgets */
    while (fgets(line, sizeof line, f)) rows++;
    fclose(f);
    ck_assert_int_eq(rows, 1000);
}
END_TEST

START_TEST(table_failed_run_keeps_partial_only)
{
    lce_table t;
    /* a stale complete file from an earlier run must not survive a failed run */
    char path[512];
    snprintf(path, sizeof path, "%s/history.tsv", dir);
    FILE *f = fopen(path, "w");
    fputs("# stale\n", f);
    fclose(f);
    ck_assert_int_eq(lce_table_open(&t, dir, "history", 3, COLS), LCE_OK);
    ck_assert(!exists("history.tsv"));
    double v[3] = {1, 2, 3};
    lce_table_row(&t, v);
    ck_assert_int_eq(lce_table_close(&t, 0), LCE_OK);
    ck_assert(!exists("history.tsv"));
    ck_assert(exists("history.partial.tsv"));
}
END_TEST

START_TEST(kv_complete_and_partial)
{
    ck_assert_int_eq(lce_write_kv(dir, "summary", "a\t1\n", 0), LCE_OK);
    ck_assert(exists("summary.partial.tsv"));
    ck_assert(!exists("summary.tsv"));
    ck_assert_int_eq(lce_write_kv(dir, "summary", "a\t1\n", 1), LCE_OK);
    ck_assert(exists("summary.tsv"));
    ck_assert(!exists("summary.partial.tsv"));
    ck_assert(!exists(".summary.tmp"));
}
END_TEST

START_TEST(unwritable_directory_fails_cleanly)
{
    lce_table t;
    ck_assert_int_eq(lce_table_open(&t, "/nonexistent/dir", "history", 3, COLS), LCE_EIO);
    ck_assert_int_eq(lce_write_kv("/nonexistent/dir", "summary", "x", 1), LCE_EIO);
    char sub[300];
    snprintf(sub, sizeof sub, "%s/a/b/c", dir);
    ck_assert_int_eq(lce_mkdir_p(sub), LCE_OK);
    ck_assert_int_eq(lce_mkdir_p(sub), LCE_OK);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("output");
    TCase *tc = tcase_create("writers");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_add_test(tc, table_complete_or_absent);
    tcase_add_test(tc, table_failed_run_keeps_partial_only);
    tcase_add_test(tc, kv_complete_and_partial);
    tcase_add_test(tc, unwritable_directory_fails_cleanly);
    suite_add_tcase(s, tc);
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    int nf = srunner_ntests_failed(sr);
    srunner_free(sr);
    return nf ? EXIT_FAILURE : EXIT_SUCCESS;
}
