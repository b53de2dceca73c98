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
 *     keep = history                 # the sweep's own key: files a complete point keeps
 *                                    # (LCE_KEEP_*; default: its summary only)
 * '#' starts a comment; CRLF and a UTF-8 BOM are accepted.  One line per key (a key
 * twice is refused), keys are those of the scene table.  The grid is the product of the
 * axes in spec order, the first axis slowest: point i has, for the last axis, value
 * i mod n_last, and so on.  lin/log values are written in the shortest form that reads
 * back to the same double.  Errors are one line "SPEC:LINE: key 'x': reason".
 *
 * A sweep folder DIR:
 *     sweep.spec          the canonical spec (scene = NAME.scene, the copy beside it)
 *     NAME.scene          the scene file as it was when the sweep was made
 *     points/ID/          one normal run per point (summary.tsv, and of the rest what
 *                         `keep` asks), plus command (the exact command line that made
 *                         it), run.log (its stderr) and point.tsv (exit, status,
 *                         start_unix_s, wall_s, cpu_s, host, continued)
 *     progress.log        one line per finished point (for progress reports only)
 *     slurm/              the Slurm engine's lists, task logs, and jobids (the jobs
 *                         submitted from DIR not yet seen gone: lce_sweep_live_job)
 *     sweep.tsv           one row per point (lce_sweep_collect)
 * ID is the point index, zero-padded to the width of the largest.  A point is complete
 * when its summary.tsv says `status complete`; anything else is rerun by the next sweep
 * over the same folder (an interrupted point continues from its checkpoint).  The folder
 * refuses a different spec or scene.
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
    int keep;              /* LCE_KEEP_* of the `keep` line (0: the summary only) */
    int keep_line;
} lce_sweep_spec;

/* What a complete point keeps beside summary.tsv, point.tsv, command and run.log: the
 * spec's `keep = history, shapes, checkpoint` (or `all`; default `summary`, none of
 * them).  Not kept files are deleted when the point completes; an unfinished point
 * keeps everything (its checkpoint.partial.bin and partial tables continue it). */
#define LCE_KEEP_HISTORY 1     /* history.tsv */
#define LCE_KEEP_SHAPES 2      /* shapes.tsv, profiles.tsv */
#define LCE_KEEP_CHECKPOINT 4  /* checkpoint.bin */
#define LCE_KEEP_ALL 7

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
 * interrupted.  A point that stopped unfinished before (point.tsv says interrupted, or
 * there is none: killed) and left checkpoint.partial.bin continues from it, `lcebeam run
 * --continue DIR/points/ID`, which gives the uninterrupted run's history bit for bit
 * (docs/checkpoint.md); a checkpoint the run refuses (exit 2) starts it again from t = 0.
 * A complete point's files beyond what the spec's `keep` asks are deleted (LCE_KEEP_*).
 * point.tsv records the child's wall and CPU time (user + system), and `continued` 1 or
 * 0.  Returns 0
 * complete, 1 failed, 2 interrupted, or a negative LCE code when the child could not be
 * started or the record not written. */
int lce_sweep_run_point(const lce_sweep *w, long i, volatile sig_atomic_t *stop);

/* Points not complete, in order, into idx (at most max); their number. */
long lce_sweep_pending(const lce_sweep *w, long *idx, long max);

/* Write DIR/sweep.tsv: a row per point (id, axis values, status, wall_s, cpu_s, host, run_id,
 * t_reached, steps, the osc_* metrics, message).  Counts by status into the optional
 * counts[5]: complete, failed, interrupted, partial, pending.  LCE_OK or LCE_EIO. */
int lce_sweep_collect(const lce_sweep *w, long counts[5], char *err, size_t errlen);

/* What a launch has done so far, from the lines of progress.log written since it began.
 * Each point of the launch counts once, by its latest line (a point run twice -- a task
 * Slurm requeued -- moves between the counts instead of adding one), and lines of points
 * outside the launch are not counted: done <= total always. */
typedef struct {
    long total;              /* points of this launch */
    long done;               /* complete + failed + interrupted */
    long complete, failed, interrupted;
    long long offset;        /* bytes of progress.log read */
    unsigned char *state;    /* per point of the sweep (internal) */
} lce_sweep_tally;

/* Called as points finish: note NULL with the counts; or a line to show (a point that
 * failed, with its run's last message; the state of a Slurm job). */
typedef void (*lce_sweep_progress_fn)(void *ctx, const lce_sweep_tally *t, const char *note, double elapsed_s);

/* A tally of the points idx[0..n) from the current end of progress.log.  LCE_OK or
 * LCE_ENOMEM. */
int lce_sweep_tally_init(lce_sweep_tally *t, const lce_sweep *w, const long *idx, long n);
/* Read the lines written since (whole lines only); fn (may be NULL) gets a note for each
 * newly failed point, then the counts if they changed.  The number of lines that changed
 * the counts. */
long lce_sweep_tally_read(lce_sweep_tally *t, const lce_sweep *w, lce_sweep_progress_fn fn, void *ctx, double el);
void lce_sweep_tally_free(lce_sweep_tally *t);

/* Lock DIR/sweep.lock (fcntl, released when fd is closed or the process ends): LCE_OK
 * with *fd open, or LCE_EPARSE with the holder's pid in *holder (0 if unknown), or
 * LCE_EIO. */
int lce_sweep_lock(const lce_sweep *w, int *fd, long *holder);

/* ---- engines (sweep_engine.c) --------------------------------------------------- */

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
    long batch;            /* points per array task (--batch); 0: from est_point_s and task_s */
    double est_point_s;    /* estimated seconds of one point */
    double task_s;         /* wanted seconds per task (default 60) */
    int throttle;          /* most tasks at once (%K, --jobs); 0: all */
    int submit;            /* run sbatch */
    int wait;              /* follow the job to its end, reporting progress meanwhile */
    const char *squeue, *scancel;   /* their paths (for wait) */
    const char *const *extra;       /* sbatch options (--slurm-opt), one #SBATCH line each */
    int n_extra;
} lce_sweep_slurm_opts;

/* The job array's layout over idx[0..n) (n >= 1): the number of tasks m into *tasks, and
 * idx rearranged so that task k runs entries [k n / m, (k + 1) n / m) -- counts equal
 * within one.  m = ceil(n / batch); with the batch chosen here (o->batch 0: about task_s
 * of points by est_point_s) and a throttle K, m is rounded up to a multiple of K, so that
 * the last wave fills every slot; at most 1000 tasks (Slurm's default MaxArraySize) and
 * at most n.  The points are dealt longest first (lce_sweep_longest_first) to the tasks in
 * snake order, so that the tasks' estimated costs differ by at most the largest point's.
 * LCE_OK or LCE_ENOMEM. */
int lce_sweep_slurm_layout(const lce_sweep *w, long *idx, long n, const lce_sweep_slurm_opts *o, long *tasks);

/* Slurm: DIR/slurm/list-V.txt (the points idx[0..n) in the layout's order), DIR/sweep.sbatch
 * (a job array of m tasks, each `lcebeam sweep-task DIR --list L --tasks M --index
 * $SLURM_ARRAY_TASK_ID`, o->extra as #SBATCH lines), then, if submit, `sbatch --parsable`
 * (sbatch is its path): the job id into jobid and a line "JOB\tLIST" appended to
 * DIR/slurm/jobids at once, and progress gets the note "submitted job N (M tasks of B
 * points)" before anything runs.  With wait, lce_sweep_follow follows it (cancelling it on
 * *stop).  *tasks, *lo, *hi: the layout (tasks, fewest and most points a task).  LCE_OK,
 * LCE_EINTR, LCE_ENOMEM, or LCE_EIO with err set. */
int lce_sweep_run_slurm(const lce_sweep *w, const char *sbatch, const long *idx, long n,
                        const lce_sweep_slurm_opts *o, volatile sig_atomic_t *stop,
                        lce_sweep_progress_fn progress, void *ctx, long *tasks, long *lo, long *hi,
                        char *jobid, size_t jidlen, char *err, size_t errlen);

/* Follow Slurm job `job` of this folder until it has left the queue: the points' lines
 * of progress.log into t (progress gets the counts and each failure as it happens), and
 * a note whenever the job's state changes ("job N: 2 running, 1 pending (Resources)",
 * from `squeue -r -j N`, asked every 2 s).  On *stop: with cancel, `scancel N` and the
 * notes "cancelling job N" and, once the queue holds none of its tasks, "job N
 * cancelled: nothing of this sweep is left in the queue" (or, after 60 s, that it is
 * still there); without, "left job N running (...)".  A job seen gone is dropped from
 * DIR/slurm/jobids.  LCE_OK (the job ended) or LCE_EINTR. */
int lce_sweep_follow(const lce_sweep *w, const lce_sweep_slurm_opts *o, const char *job, lce_sweep_tally *t,
                     int cancel, volatile sig_atomic_t *stop, lce_sweep_progress_fn progress, void *ctx);

/* The lock's other half: whether a Slurm job submitted from this folder (DIR/slurm/jobids)
 * is still in the queue (squeue; jobs gone are dropped from the file).  1 with its id, its
 * list file and its state ("2 running, 1 pending (Resources)"), 0 none, or LCE_EIO with
 * err set when it cannot be told (squeue NULL -- not installed -- or failing): the caller
 * must not run points then, they may be running there. */
int lce_sweep_live_job(const lce_sweep *w, const char *squeue, char *job, size_t jlen, char *list, size_t llen,
                       char *state, size_t slen, char *err, size_t errlen);

/* An array task: entries [index n / tasks, (index + 1) n / tasks) of the list file of n
 * points (tasks > 0; or, from scripts of earlier versions, tasks 0 and entries [index
 * batch, (index + 1) batch)), each run by lce_sweep_run_point unless already complete.
 * 0 all complete, 1 some failed, 2 interrupted, or a negative LCE code (bad list). */
int lce_sweep_run_task(const lce_sweep *w, const char *list, long batch, long tasks, long index,
                       volatile sig_atomic_t *stop, char *err, size_t errlen);

/* Slurm: estimated seconds of one run of p (cost model over steps, sections and
 * layers, calibrated on this project's scenes; for batching only). */
double lce_sweep_cost_estimate(const lce_params *p);

#endif
