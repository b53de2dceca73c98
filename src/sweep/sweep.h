/* sweep.h -- parameter sweeps: the specification, the folder of a sweep, its engines,
 * and the table that collects the points.
 *
 * Specification (a scene file whose values may be axes):
 *     scene = oscill                 # a name (SPECDIR/NAME.scene, then data/NAME.scene)
 *                                    # or a path ending in .scene or holding a '/',
 *                                    # relative to the spec's folder
 *     J = 1e3, 3e3, 1e4              # a list: an axis with these values, as written
 *     alpha = lin(0, 3.14159, 7)     # 7 values a + (b - a) i/6, the ends exact
 *     h = log(5e-6, 2e-5, 3)         # 3 values a (b/a)^(i/2), the ends exact; a, b > 0
 *     effects = both, chemical       # word-valued keys may be axes too
 *     damping = 0.5                  # a single value: fixed for every point
 * '#' starts a comment; CRLF and a UTF-8 BOM are accepted.  One line per key (a key
 * twice is refused), keys are those of the scene table.  The grid is the product of the
 * axes in spec order, the first axis slowest: point i has, for the last axis, value
 * i mod n_last, and so on.  lin/log values are written in the shortest form that reads
 * back to the same double.  Errors are one line "SPEC:LINE: key 'x': reason".
 *
 * A sweep folder DIR:
 *     sweep.spec          the canonical spec (scene = NAME.scene, the copy beside it)
 *     NAME.scene          the scene file as it was when the sweep was made
 *     points/ID/          one normal run per point (history.tsv, summary.tsv, ...),
 *                         plus command (the exact command line that made it), run.log
 *                         (its stderr) and point.tsv (exit, status, start_unix_s,
 *                         wall_s, cpu_s, host)
 *     progress.log        one line per finished point (for progress reports only)
 *     sweep.tsv           one row per point (lce_sweep_collect)
 * ID is the point index, zero-padded to the width of the largest.  A point is complete
 * when its summary.tsv says `status complete`; anything else is rerun by the next sweep
 * over the same folder.  The folder refuses a different spec or scene.
 *
 * Every engine runs each point as the same process, `lcebeam run DIR/NAME.scene --set
 * k=v ... --out DIR/points/ID` (through lce_sweep_run_point), so results do not depend
 * on the engine.  The library prints nothing; messages go to the caller's buffers.
 */
#ifndef LCE_SWEEP_H
#define LCE_SWEEP_H

#include <signal.h>
#include <stddef.h>

#include "params.h"

#define LCE_SWEEP_MAX_POINTS 1000000000L  /* ids and indices stay below this */
#define LCE_SWEEP_ASK_POINTS 1000000L     /* more than this needs yes = 1 */

typedef enum { LCE_AX_FIXED = 0, LCE_AX_LIST, LCE_AX_LIN, LCE_AX_LOG } lce_axis_kind;

typedef struct {
    char key[64];
    int line;              /* line of the spec */
    lce_axis_kind kind;
    long n;                /* number of values (1 for a fixed value) */
    double a, b;           /* lin/log ends */
    char *items;           /* fixed/list: the items, each NUL-terminated, one after the other */
    size_t *off;           /* fixed/list: offset of item j in items [n] */
} lce_sweep_line;

typedef struct {
    char file[256];        /* the spec's path (for messages) */
    char scene[256];       /* the scene as written */
    int scene_line;
    int n_lines;
    lce_sweep_line line[LCE_PARAMS_MAXKEYS];
    double n_points;       /* product of the axes (a double: no overflow) */
} lce_sweep_spec;

/* Parse a spec held in memory, as if it were the file `name`.  *out is allocated
 * (lce_sweep_spec_free); NULL on failure with the message in err.  LCE_OK, LCE_EPARSE
 * or LCE_ENOMEM.  Only checks what the text says (keys known, values well formed);
 * point values are checked by lce_sweep_validate. */
int lce_sweep_spec_parse(const char *name, const char *buf, size_t len, lce_sweep_spec **out,
                         char *err, size_t errlen);
/* The same from a file. */
int lce_sweep_spec_read(const char *path, lce_sweep_spec **out, char *err, size_t errlen);
void lce_sweep_spec_free(lce_sweep_spec *s);

/* Number of values of line k, and the text of its j-th value (j < n). */
long lce_sweep_line_count(const lce_sweep_line *l);
int lce_sweep_line_value(const lce_sweep_line *l, long j, char *buf, size_t len);
/* Whether line k is an axis (a list of two or more, or lin/log). */
int lce_sweep_line_is_axis(const lce_sweep_line *l);
/* Index of point i along line k (0 for fixed lines). */
long lce_sweep_coord(const lce_sweep_spec *s, long i, int k);

/* The canonical text of the spec with `scene` as its scene line ("key = value" lines,
 * lists joined by ", ", lin/log ends in the shortest exact form), like snprintf: the
 * length of the whole text (without NUL; it fits when < len; buf may be NULL with
 * len 0), or -1. */
int lce_sweep_spec_write(const lce_sweep_spec *s, const char *scene, char *buf, size_t len);

/* The scene file the spec names: SPECDIR/NAME.scene, then data/NAME.scene for a name;
 * a path relative to the spec's folder.  LCE_OK or LCE_EPARSE ("SPEC:LINE: key 'scene':
 * ..." naming the places tried). */
int lce_sweep_scene_path(const lce_sweep_spec *s, char *path, size_t len, char *err, size_t errlen);

/* The parameters of point i: base (the scene over the defaults), then every line of
 * the spec applied as --set, then lce_params_validate and the mesh check.  Errors name
 * the spec line (or the scene line a cross-key check blames) and the point's axis
 * values.  LCE_OK or LCE_EPARSE. */
int lce_sweep_point_params(const lce_sweep_spec *s, const lce_params *base, long i,
                           lce_params *p, char *err, size_t errlen);
/* Every point, before anything runs; more than LCE_SWEEP_ASK_POINTS points without
 * yes, or more than LCE_SWEEP_MAX_POINTS, are refused naming the axes.  LCE_OK or
 * LCE_EPARSE (the first bad point). */
int lce_sweep_validate(const lce_sweep_spec *s, const lce_params *base, int yes, char *err,
                       size_t errlen);

/* ---- the sweep folder and its points (sweep_run.c) ---------------------------- */

typedef struct {
    char dir[4096];        /* absolute path of DIR */
    char bin[4096];        /* absolute path of the lcebeam that runs the points */
    char scene[4096];      /* DIR/NAME.scene */
    lce_sweep_spec *spec;  /* the folder's canonical spec (owned) */
    long n;                /* points */
    int width;             /* digits of an id */
} lce_sweep;

/* Make DIR a sweep folder for spec (with its scene file scene_path), or check that it
 * already is one for the same spec and scene (resume).  A different spec or scene, or
 * a non-empty folder that is not a sweep folder, is refused (LCE_EPARSE, one line in
 * err).  `bin` is the program that runs points.  *out allocated (lce_sweep_free). */
int lce_sweep_open_new(const char *dir, const lce_sweep_spec *spec, const char *scene_path,
                       const char *bin, lce_sweep **out, char *err, size_t errlen);
/* Open an existing sweep folder (for sweep-task and collect). */
int lce_sweep_open(const char *dir, const char *bin, lce_sweep **out, char *err, size_t errlen);
void lce_sweep_free(lce_sweep *w);

/* Point id (zero-padded) and folder. */
void lce_sweep_id(const lce_sweep *w, long i, char *buf, size_t len);
/* Whether point i is complete (its summary.tsv says status complete). */
int lce_sweep_point_complete(const lce_sweep *w, long i);
/* The command line of point i as argv (pointers into `store`, NULL-terminated); argc,
 * or -1 when store or argv is too small. */
int lce_sweep_point_argv(const lce_sweep *w, long i, char *store, size_t len, char **argv,
                         int max);

/* Run point i: its command as a child process in a process group of its own (stdin
 * /dev/null, stderr to run.log), then point.tsv and a line of progress.log.  When *stop
 * becomes non-zero (a signal handler sets it), the child gets one SIGTERM (under Slurm,
 * which signals it too, after 2 s if it is still running) and the point is recorded as
 * interrupted.
 * point.tsv records the child's wall and CPU time (user + system).  Returns 0
 * complete, 1 failed, 2 interrupted, or a negative LCE code when the child could not be
 * started or the record not written. */
int lce_sweep_run_point(const lce_sweep *w, long i, volatile sig_atomic_t *stop);

/* Points not complete, in order, into idx (at most max); their number. */
long lce_sweep_pending(const lce_sweep *w, long *idx, long max);

/* Write DIR/sweep.tsv: a row per point (id, axis values, status, wall_s, cpu_s, host, run_id,
 * t_reached, steps, the osc_* metrics, message).  Counts by status into the optional
 * counts[5]: complete, failed, interrupted, partial, pending.  LCE_OK or LCE_EIO. */
int lce_sweep_collect(const lce_sweep *w, long counts[5], char *err, size_t errlen);

/* Whole lines of progress.log after *offset (advanced past them): points finished since;
 * those not complete are added to *failed (may be NULL). */
long lce_sweep_progress(const lce_sweep *w, long long *offset, long *failed);

/* Lock DIR/sweep.lock (fcntl, released when fd is closed or the process ends): LCE_OK
 * with *fd open, or LCE_EPARSE with the holder's pid in *holder (0 if unknown), or
 * LCE_EIO. */
int lce_sweep_lock(const lce_sweep *w, int *fd, long *holder);

/* ---- engines (sweep_engine.c) --------------------------------------------------- */

/* Called after points finish: done (this launch), total (this launch), failed. */
typedef void (*lce_sweep_progress_fn)(void *ctx, long done, long total, long failed, double elapsed_s);

/* Run points idx[0..n) one after the other in this process's children.  LCE_OK, or
 * LCE_EINTR when *stop ended it (the running point gets SIGTERM, is recorded
 * interrupted and reruns next time). */
int lce_sweep_run_serial(const lce_sweep *w, const long *idx, long n, volatile sig_atomic_t *stop,
                         lce_sweep_progress_fn progress, void *ctx);

/* Absolute path of program `name` found in PATH; LCE_OK or LCE_EARG. */
int lce_sweep_which(const char *name, char *path, size_t len);

typedef struct {
    int jobs;                  /* slots per host (--jobs) */
    long batch;                /* points per claim (--batch); 0: 1 */
    const char *sshloginfile;  /* passed through, may be NULL */
} lce_sweep_parallel_opts;

/* GNU parallel (its path in `parallel`) as a pool of workers that take the points from
 * one queue, so that no slot idles while points remain (a long point does not hold up
 * a batch behind it).  The queue, DIR/queue-V.txt, lists idx[0..n) (put in the order
 * to run them: lce_sweep_longest_first); its counter DIR/queue-V.txt.next says how
 * many entries are taken (lce_sweep_claim).  One parallel job per slot, `lcebeam
 * sweep-task DIR --queue DIR/queue-V.txt --claim B --worker K`, with parallel's --jobs,
 * --joblog DIR/parallel.joblog and --sshloginfile (slots: --jobs per host, or the
 * host's own N/ count): parallel's cost (~0.4 s CPU to start, ~35 ms a job here) is
 * paid once per slot, not per point.  On *stop the queue is closed (no worker takes
 * another point) and parallel gets SIGTERM, which it passes on once to the workers,
 * which forward one to their points (--termseq TERM,10000,KILL,25: ten seconds to
 * record the partial points).  *workers reports the pool.  LCE_OK, LCE_EINTR, or LCE_EIO with err set. */
int lce_sweep_run_parallel(const lce_sweep *w, const char *parallel, const long *idx, long n,
                           const lce_sweep_parallel_opts *o, volatile sig_atomic_t *stop,
                           lce_sweep_progress_fn progress, void *ctx, long *workers, char *err,
                           size_t errlen);

/* Take the next `claim` entries of the queue: the first index into *first (they are
 * entries *first .. *first + claim - 1, those below the queue's length are real), under
 * an fcntl lock of the counter file (local and network file systems).  do_close = 1
 * closes the queue instead (every later claim finds it empty).  LCE_OK or LCE_EIO. */
int lce_sweep_claim(const char *queue, long claim, int do_close, long *first);

/* A worker: claims entries of the queue and runs their points (lce_sweep_run_point)
 * until the queue is empty, closed, or *stop.  0 all it ran complete, 1 some failed, 2
 * interrupted, or a negative LCE code (bad queue). */
int lce_sweep_run_queue(const lce_sweep *w, const char *queue, long claim, volatile sig_atomic_t *stop,
                        char *err, size_t errlen);

/* Order idx[0..n) longest first (lce_sweep_cost_estimate of each point; ties keep
 * their order), the order that lets a pool end together.  LCE_OK, or LCE_EPARSE /
 * LCE_ENOMEM (idx unchanged). */
int lce_sweep_longest_first(const lce_sweep *w, long *idx, long n);

typedef struct {
    long batch;            /* points per array task; 0: from est_point_s and task_s */
    double est_point_s;    /* estimated seconds of one point */
    double task_s;         /* wanted seconds per task (default 60) */
    int throttle;          /* most tasks at once (%K); 0: all */
    int submit;            /* run sbatch */
    int wait;              /* sbatch --wait, reporting progress meanwhile */
} lce_sweep_slurm_opts;

/* Slurm: DIR/slurm/list-K.txt (the points idx[0..n)), DIR/sweep.sbatch (a job array of
 * ceil(n / batch) tasks, each `lcebeam sweep-task DIR --list ... --batch B --index
 * $SLURM_ARRAY_TASK_ID`), then, if submit, `sbatch --parsable [--wait]` (sbatch is its
 * path); the job id into jobid.  *batch_used and *tasks report the layout.  LCE_OK,
 * LCE_EINTR, or LCE_EIO with err set. */
int lce_sweep_run_slurm(const lce_sweep *w, const char *sbatch, const long *idx, long n,
                        const lce_sweep_slurm_opts *o, volatile sig_atomic_t *stop,
                        lce_sweep_progress_fn progress, void *ctx, long *batch_used, long *tasks,
                        char *jobid, size_t jidlen, char *err, size_t errlen);

/* An array task: entries [index*batch, (index+1)*batch) of the list file, each run by
 * lce_sweep_run_point unless already complete.  0 all complete, 1 some failed, 2
 * interrupted, or a negative LCE code (bad list). */
int lce_sweep_run_task(const lce_sweep *w, const char *list, long batch, long index,
                       volatile sig_atomic_t *stop, char *err, size_t errlen);

/* Slurm: estimated seconds of one run of p (cost model over steps, sections and
 * layers, calibrated on this project's scenes; for batching only). */
double lce_sweep_cost_estimate(const lce_params *p);

#endif
