/* main_cli.h -- what main.c, main_sweep.c and main_stability.c (the program, not the
 * library) share: the one-line message writer, the scene loader and the provenance of a
 * summary, the commands. */
#ifndef LCE_MAIN_CLI_H
#define LCE_MAIN_CLI_H

#include <stddef.h>
#include <time.h>

#include "params.h"

enum { EXIT_IO = 1, EXIT_INPUT = 2, EXIT_SOLVER = 3, EXIT_BUSY = 75 };

/* One line "lcebeam: ..." on stderr; control characters escaped. */
void msg(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* lcebeam sweep SPEC ..., lcebeam collect DIR, and the engines' hidden
 * lcebeam sweep-task DIR ID | DIR --list FILE --batch B --index K.  Exit status. */
int cmd_sweep(int argc, char **argv);
int cmd_collect(int argc, char **argv);
int cmd_sweep_task(int argc, char **argv);
/* lcebeam stability SCENE ... (main_stability.c).  Exit status. */
int cmd_stability(int argc, char **argv);
/* lcebeam fit SCENE --data FILE --fit KEYS ... (main_fit.c).  Exit status. */
int cmd_fit(int argc, char **argv);
/* lcebeam cycle SCENE ... (main_cycle.c).  Exit status. */
int cmd_cycle(int argc, char **argv);

/* The options every scene command shares (main.c). */
typedef struct {
    const char *out;     /* --out, or NULL */
    int force;
    int nset;            /* --set arguments given */
    double ckpt_every;   /* --checkpoint-every SECONDS, or -1 */
} run_opts;
/* A command's own option at argv[i]: the number of arguments it used (0: not its own),
 * or minus the exit status after saying what is wrong. */
typedef int (*scene_opt_fn)(int argc, char **argv, int i, void *ctx);
/* argv[2] read into p over the defaults (base: as read, before --set), then the options
 * (--set; --out and --force when has_out, and --checkpoint-every when has_out == 1 (run);
 * extra's own); validated.  0, or the exit
 * status after saying why. */
int load_scene(int argc, char **argv, int has_out, lce_params *p, lce_params *base, run_opts *o,
               scene_opt_fn extra, void *ctx);
/* out/NAME, or out/NAME-HASH when the settings differ from base (main.c). */
void default_dir(const lce_params *p, const lce_params *base, char *dir, size_t len);
/* summary.tsv's first lines: run_id, program, version, build, command, cwd, host,
 * start_utc, scene.  The length written (snprintf's). */
int provenance(char *buf, size_t len, int argc, char **argv, const lce_params *p, const char *run_id,
               time_t start);

/* Run s into dir (lce_out_open with oo), print the warnings, catch the signals, write
 * the summary (provenance, extra lines, the solver's), commit or keep the partial files,
 * report in one line; label names the input in a failure message.  Frees s.  Exit
 * status. */
#include "output.h"
#include "split.h"
int run_split(int argc, char **argv, lce_split *s, const lce_params *p, const char *dir,
              const lce_out_opts *oo, const char *label, const char *extra);

/* The key reference of `lcebeam keys` (main_keys.c, on the public API only): markdown = 0
 * plain text (wrapped for a terminal), 1 the Markdown of docs/keys.md.  only (n names,
 * n = 0: all) restricts it to those keys, without the conventions.  LCEBEAM_OK,
 * LCEBEAM_EARG (a name in only is not a key: *bad points to it), LCEBEAM_ENOMEM or
 * LCEBEAM_EIO (a write failed). */
#include <stdio.h>
int keyref_write(FILE *f, int markdown, const char *const *only, int n, const char **bad);

/* "--checkpoint-every S": S >= 0 into *v, or the exit status after saying why. */
int parse_seconds(const char *opt, const char *arg, double *v);

/* lcebeam run --continue DIR [--set key=value]... (main_continue.c).  Exit status. */
int cmd_continue(int argc, char **argv);

#endif
