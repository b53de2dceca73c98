/* util_scene.h -- helpers shared by the Check suites that drive the coupled solver:
 * load a shipped scene, apply a setting, step to a time, scratch directories; and by the
 * suites that run the binary: find it, start it with captured output, wait for it. */
#ifndef LCE_TEST_UTIL_SCENE_H
#define LCE_TEST_UTIL_SCENE_H

#include <sys/types.h>

#include "split_impl.h"   /* the suites read the solver's state */

/* Columns of history.tsv (README; split.c HIST_COLS): t .. split_iters, then the energy
 * ledger E_grav W_light W_diss W_num, then tip_vy. */
#define HIST_NCOL 21

/* data/NAME.scene over the defaults (asserts it parses). */
void load(lce_params *p, const char *scene);
/* One "key=value" through the --set path, then the cross-key validation (asserted). */
void set(lce_params *p, const char *kv);

/* Fixed steps of p->dt to t_end in-process (no files), landing on every light switch,
 * restart flagged after each; `probe` (may be NULL) after every accepted step.
 * Returns the first failure code. */
typedef void (*probe_fn)(const lce_split *s, void *ctx);
int run_to(lce_split *s, double t_end, probe_fn probe, void *ctx);

/* lce_split_run into the run folder dir as `lcebeam run --force` does it: open the
 * folder, run, write the summary and commit (complete) or keep the partial files;
 * returns the run's code.  The folder's own failures are asserted. */
int run_into(lce_split *s, const char *dir, volatile sig_atomic_t *stop);

/* A fresh directory under /tmp (into tmpdir), and its removal. */
extern char tmpdir[256];
void mk_tmp(void);
void rm_tmp(void);
/* DIR/NAME exists. */
int exists(const char *dir, const char *name);
/* The whole file, NUL-terminated (malloc'ed, *n bytes), or NULL if it cannot be opened. */
char *read_all(const char *path, size_t *n);

/* An output table DIR/NAME.tsv in memory (first line "# " + names, other '#' lines
 * skipped, then rows). */
#define TAB_ROWS 4096
#define TAB_COLS 32
typedef struct {
    int n, nc;
    char name[TAB_COLS][32];
    double v[TAB_ROWS][TAB_COLS];
} table_t;
void read_table(const char *dir, const char *name, table_t *t);
/* Column index of `name` (asserts it exists). */
int table_col(const table_t *t, const char *name);

/* Fixture of a binary-level suite: the program under test, $LCE_BIN (default
 * bin/lcebeam, built with make if missing), as an absolute path into bin[PATH_MAX] (runs
 * may chdir); the repository root (the cwd of the suite) into root[PATH_MAX]; a fresh
 * scratch directory /tmp/lce_test_SUITE.XXXXXX into tmp[PATH_MAX].  bin_teardown removes
 * the scratch directory. */
void bin_setup(char *bin, char *root, char *tmp, const char *suite);
void bin_teardown(const char *tmp);
/* Start bin with args (NULL-terminated, without argv[0]) in directory cwd, stdin from
 * /dev/null, stdout and stderr into the files out and err.  Returns the child's pid. */
pid_t bin_spawn(const char *bin, const char *cwd, const char *const *args, const char *out,
                const char *err);
/* Wait for the child: its exit status, or 128 + the signal that ended it. */
int bin_wait(pid_t pid);

#endif
