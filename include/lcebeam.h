/* lcebeam.h -- the public C API of lcebeam: photo-actuated liquid-crystal-elastomer
 * beams under light (a scene, a run of it, the linear stability of its lit equilibrium,
 * a fit of its keys to measured data).
 * This header is all a user includes; link with `pkg-config --cflags --libs lcebeam`
 * (docs/api.md has a tour and the example examples/tip.c).
 *
 * Conventions (the SUNDIALS/CVODE kind):
 *   - Opaque handles: lcebeam_scene, lcebeam_run, lcebeam_stability, lcebeam_find,
 *     lcebeam_fit.  Each is made by a *_new/_load/_copy function that returns a status
 *     and the handle through its `out` argument, and released by its *_free (NULL does
 *     nothing).
 *   - Every function that can fail returns a status: LCEBEAM_OK (0) or a negative
 *     LCEBEAM_E* code.  The message of the last failure on a handle is
 *     lcebeam_*_errmsg(h): one line, the text the command line prints after "lcebeam: "
 *     (a bad key: "--set: key 'J': ..."; a bad file: "FILE:LINE: key 'x': reason").
 *     Constructors write theirs into the caller's err buffer (errlen bytes, may be
 *     NULL/0).  A NULL handle gives LCEBEAM_EARG (and a getter of a number returns NaN,
 *     of a count 0, of a string NULL).  Nothing is left half made: a constructor that
 *     fails leaves *out NULL and has released what it took.
 *   - The library never prints, never exits, never touches signals.
 *   - Memory: every buffer passed in is the caller's and is only read or written during
 *     the call.  Pointers returned (const char *, const double *) are borrowed: they
 *     point into the handle and stay valid until the next call that changes it (an
 *     advance, a set) or its free.  Copy with the *_copy functions into buffers of
 *     your own.
 *   - Units: SI throughout (keys: `lcebeam keys`, docs/keys.md).
 *   - Threads: handles are independent, there is no global mutable state (the
 *     allocator's fault-injection hook, lce_alloc.h, is for the tests only).  Different
 *     handles may be used in different threads at the same time, and two runs at once
 *     give exactly the bits each gives alone; one handle must not be used by two threads
 *     at once, with one exception: lcebeam_run_cancel may be called from any thread (or
 *     a signal handler) while another advances the run.  A scene may be read (a run or
 *     an analysis made from it) by several threads at once as long as none sets it; a
 *     run copies its scene.
 */
#ifndef LCEBEAM_H
#define LCEBEAM_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define LCEBEAM_API __attribute__((visibility("default")))
#else
#define LCEBEAM_API
#endif

/* ---- version -------------------------------------------------------------------------
 * The header's version; lcebeam_version() is the library's at run time ("0.3.0"), and
 * lcebeam_version_number() MAJOR*10000 + MINOR*100 + PATCH, to compare against
 * LCEBEAM_VERSION_NUMBER.  The shared library's soname carries MAJOR. */
#define LCEBEAM_VERSION_MAJOR 0
#define LCEBEAM_VERSION_MINOR 3
#define LCEBEAM_VERSION_PATCH 0
#define LCEBEAM_VERSION_NUMBER \
    (LCEBEAM_VERSION_MAJOR * 10000 + LCEBEAM_VERSION_MINOR * 100 + LCEBEAM_VERSION_PATCH)
LCEBEAM_API const char *lcebeam_version(void);
LCEBEAM_API int lcebeam_version_number(void);
/* The build: `git describe` of the checkout it was built from, or "unknown". */
LCEBEAM_API const char *lcebeam_build(void);

/* ---- status codes ------------------------------------------------------------------ */
enum {
    LCEBEAM_OK = 0,
    LCEBEAM_ENOMEM = -1,   /* no memory */
    LCEBEAM_EPARSE = -2,   /* bad input: a key, a value, a file, a scene (see the message) */
    LCEBEAM_ENEWTON = -3,  /* Newton did not converge (a run's stage, a steady state) */
    LCEBEAM_ENAN = -4,     /* a stage produced NaN or Inf */
    LCEBEAM_ELAPACK = -5,  /* a factorization failed */
    LCEBEAM_ESPLIT = -6,   /* the staggered iteration did not converge */
    LCEBEAM_EIO = -7,      /* a file could not be read or written */
    LCEBEAM_EINTR = -8,    /* the run was cancelled (lcebeam_run_cancel, a callback) */
    LCEBEAM_EDTMIN = -9,   /* a step was rejected down to dt_min */
    LCEBEAM_EARG = -10,    /* a bad argument: a NULL handle, a name that is not a column */
    LCEBEAM_EBUSY = -11,   /* the output folder is in use by another run */
    LCEBEAM_EEXIST = -12,  /* the output folder holds a complete run (force = 0) */
    LCEBEAM_ESTATE = -13   /* not in this state: a run advanced after it ended, an output
                            * folder asked for after the first step */
};
/* A short text for a code ("no memory", ...); never NULL. */
LCEBEAM_API const char *lcebeam_strerror(int code);

/* The blocks the library holds now, over every handle of the process (an atomic count:
 * a leak check for tests and bindings; 0 when every handle has been freed). */
LCEBEAM_API long lcebeam_live_blocks(void);

/* ---- keys ----------------------------------------------------------------------------
 * The scene keys, as `lcebeam keys` lists them. */
enum { LCEBEAM_KEY_REAL = 0, LCEBEAM_KEY_INT = 1, LCEBEAM_KEY_WORD = 2 };
typedef struct {
    const char *name;          /* "J" */
    const char *unit;          /* SI unit, "-" for none */
    const char *doc;           /* one-line meaning */
    const char *group;         /* the heading it is listed under ("Light", ...) */
    int kind;                  /* LCEBEAM_KEY_* */
    const char *const *words;  /* LCEBEAM_KEY_WORD: the allowed words, NULL-terminated */
    double def;                /* the default (a word key: its index in words) */
    const char *def_word;      /* a word key: the default word ("on"); else NULL */
    double lo, hi;             /* valid range: lo < v (lo_open) or lo <= v, and v <= hi */
    int lo_open;
} lcebeam_key;
LCEBEAM_API int lcebeam_nkeys(void);
/* Key i (0 <= i < lcebeam_nkeys()) into *info (its strings are static).  LCEBEAM_OK or
 * LCEBEAM_EARG. */
LCEBEAM_API int lcebeam_key_info(int i, lcebeam_key *info);
/* The index of the key `name`, or -1. */
LCEBEAM_API int lcebeam_key_find(const char *name);
/* The key nearest to `name` (a misspelling: "Jx" gives "J"), the "did you mean" of the
 * messages; NULL when none is near. */
LCEBEAM_API const char *lcebeam_key_suggest(const char *name);
/* The scenes shipped with lcebeam (data/NAME.scene), embedded in the library: how many,
 * and the name of scene i ("bend"), NULL outside. */
LCEBEAM_API int lcebeam_nscenes(void);
LCEBEAM_API const char *lcebeam_scene_builtin_name(int i);

/* ---- a scene -------------------------------------------------------------------------
 * Every parameter of a run: the defaults (the paper's Table 2), then a scene file, then
 * keys set one by one (as --set on the command line: the same parsing, range checks and
 * messages). */
typedef struct lcebeam_scene lcebeam_scene;
/* The defaults, named "scene". */
LCEBEAM_API int lcebeam_scene_new(lcebeam_scene **out, char *err, size_t errlen);
/* A scene file (its name: the base name without ".scene").  LCEBEAM_EPARSE with
 * "FILE:LINE: key 'x': reason" or "FILE: cannot open: ..." in err. */
LCEBEAM_API int lcebeam_scene_load(const char *path, lcebeam_scene **out, char *err, size_t errlen);
/* A shipped scene by name ("bend"): as lcebeam_scene_load("data/bend.scene") in the
 * source tree.  LCEBEAM_EPARSE for a name not shipped. */
LCEBEAM_API int lcebeam_scene_load_builtin(const char *name, lcebeam_scene **out, char *err, size_t errlen);
/* A scene from text (len bytes) as if read from a file named `name` (messages name it). */
LCEBEAM_API int lcebeam_scene_load_string(const char *name, const char *text, size_t len, lcebeam_scene **out,
                                          char *err, size_t errlen);
/* A copy of src. */
LCEBEAM_API int lcebeam_scene_copy(const lcebeam_scene *src, lcebeam_scene **out);
LCEBEAM_API void lcebeam_scene_free(lcebeam_scene *sc);
/* Set key to value (its text: "800", "1e-3", "on", "clamped-free").  LCEBEAM_OK, or
 * LCEBEAM_EPARSE with the command line's message ("--set: key 'J': ...", with a
 * "did you mean" for a near miss); the scene is then unchanged. */
LCEBEAM_API int lcebeam_scene_set(lcebeam_scene *sc, const char *key, const char *value);
/* The same with a number (written %.17g; a word key takes its index, 0 = the first). */
LCEBEAM_API int lcebeam_scene_set_real(lcebeam_scene *sc, const char *key, double value);
/* The same with the command line's argument as given, "key=value" (a text without '='
 * or with a control character gets the command line's message). */
LCEBEAM_API int lcebeam_scene_set_arg(lcebeam_scene *sc, const char *key_value);
/* Where key was last given: > 0 the line of the scene file, -1 a set (lcebeam_scene_set*),
 * 0 not given (the default).  LCEBEAM_EARG for an unknown key or NULL. */
LCEBEAM_API int lcebeam_scene_key_line(const lcebeam_scene *sc, const char *key);
/* The value of key as a scene file writes it, into buf (len bytes).  LCEBEAM_EARG for
 * an unknown key or a buffer too small. */
LCEBEAM_API int lcebeam_scene_get(const lcebeam_scene *sc, const char *key, char *buf, size_t len);
/* The value as a number (a word key: its index).  NaN for an unknown key or NULL. */
LCEBEAM_API double lcebeam_scene_get_real(const lcebeam_scene *sc, const char *key);
/* The scene's name ("bend"). */
LCEBEAM_API const char *lcebeam_scene_name(const lcebeam_scene *sc);
/* The cross-key checks a run makes (lit_from < lit_to, the mesh, ...): LCEBEAM_OK or
 * LCEBEAM_EPARSE with the message (naming where the key was set). */
LCEBEAM_API int lcebeam_scene_validate(lcebeam_scene *sc);
/* The warnings on the settings as they are now (a value that looks like another unit,
 * a key without effect): how many (this call collects them into sc: a write, for the
 * thread rules), and message i (borrowed, until the next set or count). */
LCEBEAM_API int lcebeam_scene_nwarnings(lcebeam_scene *sc);
LCEBEAM_API const char *lcebeam_scene_warning(const lcebeam_scene *sc, int i);
/* The discretization a run takes from tol (n_s, n_z, dt and why; the keys stay as set),
 * the text `lcebeam params` prints as its last comment, into buf (len bytes; "?" when it
 * cannot be worked out).  The warnings of that choice (a coarse dt set by hand, ...)
 * replace those lcebeam_scene_nwarnings collected: how many (read them with
 * lcebeam_scene_warning), or a negative code. */
LCEBEAM_API int lcebeam_scene_discretization(lcebeam_scene *sc, char *buf, size_t len);
/* The whole scene as a scene file (what `lcebeam params` prints) into buf: the length
 * it needs (excluding the NUL; >= len: cut), or a negative code. */
LCEBEAM_API int lcebeam_scene_write(const lcebeam_scene *sc, char *buf, size_t len);
/* The last failure's message on sc ("" if none). */
LCEBEAM_API const char *lcebeam_scene_errmsg(const lcebeam_scene *sc);

/* ---- a run ----------------------------------------------------------------------------
 * The time loop of `lcebeam run` on a copy of a scene, the history kept in memory.  The
 * same scene gives the same history as the command line's history.tsv, bit for bit. */
typedef struct lcebeam_run lcebeam_run;
/* A run of sc (copied; sc may be freed or changed after).  Validates the scene and sets
 * up the solver; all memory of the run, the history included, is taken here.
 * LCEBEAM_EPARSE (the message of a bad scene), LCEBEAM_ENOMEM. */
LCEBEAM_API int lcebeam_run_new(const lcebeam_scene *sc, lcebeam_run **out, char *err, size_t errlen);
LCEBEAM_API void lcebeam_run_free(lcebeam_run *run);

/* Callbacks (optional; set before or between advances; NULL removes).  They run in the
 * thread that advances the run, inside the time loop.
 *   row:      each history row as it is made (t = 0, each output time, each light
 *             switch, t_end): v[0..n) in column order (lcebeam_run_column_name); a
 *             non-zero return cancels the run before its next step (LCEBEAM_EINTR);
 *   progress: about every 0.25 s of wall time: the time reached and t_end [s], the
 *             steps so far, the wall time of this advance [s]. */
typedef int (*lcebeam_row_fn)(void *ctx, const double *v, int n);
typedef void (*lcebeam_progress_fn)(void *ctx, double t, double t_end, long steps, double wall_s);
LCEBEAM_API int lcebeam_run_set_row_fn(lcebeam_run *run, lcebeam_row_fn fn, void *ctx);
LCEBEAM_API int lcebeam_run_set_progress_fn(lcebeam_run *run, lcebeam_progress_fn fn, void *ctx);
/* Ask the run to stop: the advance under way (in any thread) returns LCEBEAM_EINTR after
 * the step it is taking, its state whole; the run has then ended.  Async-signal-safe and
 * thread-safe (an atomic flag); NULL does nothing. */
LCEBEAM_API void lcebeam_run_cancel(lcebeam_run *run);
/* Write the usual run folder (history.tsv, shapes.tsv, profiles.tsv, summary.tsv,
 * checkpoint; output.h) into dir as well, committed when the run ends complete; force:
 * replace a complete run there.  Before the first advance only (LCEBEAM_ESTATE after);
 * the folder is opened (and locked) here: LCEBEAM_EBUSY, LCEBEAM_EEXIST, LCEBEAM_EIO. */
LCEBEAM_API int lcebeam_run_set_output(lcebeam_run *run, const char *dir, int force);

/* Advance to time t [s]: steps until the first accepted state at or beyond t (steps
 * land on every output time, so an output time is reached exactly), or t_end.  The
 * steps are those of an uninterrupted run.  LCEBEAM_OK; LCEBEAM_EINTR (cancelled); a
 * solver failure (LCEBEAM_EDTMIN, _ENEWTON, _ESPLIT, _ENAN, _ELAPACK: the message is
 * the command line's "SCENE: step rejected down to dt_min at t = ... (advice)"); LCEBEAM_EIO;
 * LCEBEAM_ESTATE when the run has ended (reached t_end, failed or was cancelled).
 * After any status but LCEBEAM_OK short of t_end the run has ended; the history up to
 * its last accepted state stays readable. */
LCEBEAM_API int lcebeam_run_advance(lcebeam_run *run, double t);
/* Advance to t_end (the scene's).  LCEBEAM_ESTATE when asked twice. */
LCEBEAM_API int lcebeam_run_solve(lcebeam_run *run);
/* Time of the accepted state [s]; the scene's t_end [s]; 1 once the run has ended. */
LCEBEAM_API double lcebeam_run_time(const lcebeam_run *run);
LCEBEAM_API double lcebeam_run_t_end(const lcebeam_run *run);
LCEBEAM_API int lcebeam_run_done(const lcebeam_run *run);
/* The status the run ended with (LCEBEAM_OK while it goes on or ended complete). */
LCEBEAM_API int lcebeam_run_status(const lcebeam_run *run);

/* The history: the columns of history.tsv (t, tip_x, tip_y, stress, ...; docs/output.md),
 * one row per output.  Column j's name (NULL outside); the index of a name (-1). */
LCEBEAM_API int lcebeam_run_ncols(const lcebeam_run *run);
LCEBEAM_API const char *lcebeam_run_column_name(const lcebeam_run *run, int j);
LCEBEAM_API int lcebeam_run_column_index(const lcebeam_run *run, const char *name);
LCEBEAM_API long lcebeam_run_nrows(const lcebeam_run *run);
/* Column `name`: a borrowed pointer to its nrows values (contiguous), or NULL (unknown
 * name: LCEBEAM_EARG in the run's errmsg). */
LCEBEAM_API const double *lcebeam_run_column(lcebeam_run *run, const char *name, long *nrows);
/* Copy column `name` into buf (cap values): the rows copied are min(nrows, cap); returns
 * LCEBEAM_OK or LCEBEAM_EARG. */
LCEBEAM_API int lcebeam_run_copy_column(lcebeam_run *run, const char *name, double *buf, long cap, long *nrows);

/* The summary: the lines of summary.tsv the solver writes (every key in force, the
 * models and discretization chosen, status, t_reached, the statistics, the osc_* metrics
 * of a dynamic run, warnings), "name\tvalue\n" each, as the run stands now.
 *   lcebeam_run_summary:      the whole text into buf: the length it needs, or < 0;
 *   lcebeam_run_summary_get:  the text of one value into buf (LCEBEAM_EARG: no such name);
 *   lcebeam_run_summary_real: one value as a number (NaN: no such name, or not a number). */
LCEBEAM_API int lcebeam_run_summary(lcebeam_run *run, char *buf, size_t len);
LCEBEAM_API int lcebeam_run_summary_get(lcebeam_run *run, const char *name, char *buf, size_t len);
LCEBEAM_API double lcebeam_run_summary_real(lcebeam_run *run, const char *name);

/* The statistics of the run so far (the counters summary.tsv lists). */
typedef struct {
    long steps, rejected_steps, rejected_error, rejected_solver;
    long split_iters, newton_iters, rod_calls;
    int split_iters_max;
    double dt_min_used, dt_max_used;   /* over accepted steps [s] */
    double wall_s;                     /* the time loop's wall time, output excluded [s] */
    double wall_photo_s, wall_heat_s, wall_rod_s, wall_output_s;
} lcebeam_stats;
LCEBEAM_API int lcebeam_run_get_stats(const lcebeam_run *run, lcebeam_stats *st);

/* The warnings of the run: on the settings (at lcebeam_run_new) and from the steps
 * taken (at the end): how many, message i (borrowed). */
LCEBEAM_API int lcebeam_run_nwarnings(const lcebeam_run *run);
LCEBEAM_API const char *lcebeam_run_warning(const lcebeam_run *run, int i);
/* The last failure's message on run ("" if none). */
LCEBEAM_API const char *lcebeam_run_errmsg(const lcebeam_run *run);

/* ---- the linear stability of the lit equilibrium (docs/stability.md) -------------------
 * What `lcebeam stability SCENE` computes: the steady state, every eigenvalue of the
 * system linearized about it (pairs once, the upper one), largest growth rate first,
 * and what each eigenvector is made of. */
typedef struct lcebeam_stability lcebeam_stability;
typedef struct {
    double sigma;       /* growth rate Re(lambda) [1/s] */
    double omega;       /* angular frequency Im(lambda) >= 0 [rad/s] */
    double freq_Hz;     /* omega / (2 pi) */
    int rod_mode;       /* the rod's own mode it is nearest (1 = lowest; 0 none) */
    double share_rod, share_photo, share_heat;   /* of the eigenvector's strain norm */
} lcebeam_mode;
typedef struct {
    const char *steady_method;  /* "newton", "newton with continuation in J", "time march ..." */
    int steady_iters;
    double steady_residual;     /* [rad] */
    double tip_x, tip_y, tip_theta;   /* the equilibrium's tip [m], [rad] */
    int n_full, n_reduced;      /* unknowns of the full and the reduced system */
} lcebeam_steady;
/* The analysis of sc (copied).  LCEBEAM_EPARSE when it does not apply (pulsed light,
 * decay = off under light, inertia = off, grazing light) with the command line's
 * message; LCEBEAM_ENEWTON (no steady state: "SCENE: ..."), LCEBEAM_ELAPACK, _ENOMEM. */
LCEBEAM_API int lcebeam_stability_new(const lcebeam_scene *sc, lcebeam_stability **out, char *err, size_t errlen);
LCEBEAM_API void lcebeam_stability_free(lcebeam_stability *st);
LCEBEAM_API int lcebeam_stability_nmodes(const lcebeam_stability *st);
/* Mode i (0: the leading one) into *m.  LCEBEAM_OK or LCEBEAM_EARG. */
LCEBEAM_API int lcebeam_stability_mode(const lcebeam_stability *st, int i, lcebeam_mode *m);
LCEBEAM_API int lcebeam_stability_steady(const lcebeam_stability *st, lcebeam_steady *s);
/* The rod's own undamped frequencies at the equilibrium [rad/s], ascending (borrowed). */
LCEBEAM_API const double *lcebeam_stability_rod_omega(const lcebeam_stability *st, int *n);

/* --find: the value of a real key in [lo, hi] where the leading pair crosses sigma = 0
 * (`lcebeam stability --find KEY=LO:HI [--find-all] [--points N]`). */
typedef struct lcebeam_find lcebeam_find;
typedef struct {
    double value;       /* the key's value where sigma = 0 [the key's unit] */
    double freq_Hz;     /* the onset frequency there */
    double width;       /* the final bracket's width */
    int refined;        /* 1: to rtol 1e-6; 0: a bracket only (a point inside not analysable) */
    int direction;      /* +1 sigma rises through 0 with the key, -1 falls */
    /* the error (issue 21): value and freq_Hz are Richardson's extrapolation from the
     * crossing solved on n_s elements (fine) and n_s_coarse (coarse), with the
     * discretization tol chooses; err, freq_err the fine solve's error they estimate (a
     * bound on the extrapolated value's; NAN: not estimated).  summary.tsv's critical_KEY
     * is value printed to the digits err supports, critical_KEY_fine the fine value. */
    double err, freq_err;
    double fine, coarse, freq_fine, freq_coarse;
    int n_s, n_s_coarse;
} lcebeam_crossing;
typedef struct {
    double value;       /* the key's value */
    int ok;             /* 0: the analysis did not apply there */
    double sigma, freq_Hz, tip_x, tip_y;
} lcebeam_path_point;
/* all: every crossing (else the first from lo); points: grid samples (0: 16; else
 * 3..128).  LCEBEAM_OK with 0 or more crossings; LCEBEAM_EPARSE (a bad key or range,
 * the analysis does not apply: the command line's message), LCEBEAM_ENOMEM. */
LCEBEAM_API int lcebeam_find_new(const lcebeam_scene *sc, const char *key, double lo, double hi, int all,
                                 int points, lcebeam_find **out, char *err, size_t errlen);
LCEBEAM_API void lcebeam_find_free(lcebeam_find *f);
LCEBEAM_API int lcebeam_find_ncrossings(const lcebeam_find *f);
LCEBEAM_API int lcebeam_find_crossing(const lcebeam_find *f, int i, lcebeam_crossing *c);
/* Every value analysed, sorted by value. */
LCEBEAM_API int lcebeam_find_npath(const lcebeam_find *f);
LCEBEAM_API int lcebeam_find_path(const lcebeam_find *f, int i, lcebeam_path_point *pt);
/* Points skipped and why (the first reason; "" none). */
LCEBEAM_API int lcebeam_find_nskipped(const lcebeam_find *f);
LCEBEAM_API const char *lcebeam_find_note(const lcebeam_find *f);

/* ---- fit: scene keys calibrated against a measured history (docs/fit.md) ---------------
 * What `lcebeam fit SCENE --data FILE --fit KEY[,KEY...] [--jobs N] [--max-runs N]`
 * computes, in memory (no folder is written): weighted least squares by bounded
 * Levenberg-Marquardt, the keys' standard errors, 95 % intervals and correlations, the
 * model at the data's times.  The same scene, data and keys give the numbers of fit.tsv,
 * fit_corr.tsv and fit_history.tsv bit for bit. */
typedef struct lcebeam_fit lcebeam_fit;
typedef struct {
    const char *name, *unit;   /* the key ("zeta") and its SI unit (static strings) */
    int log_scale;             /* 1: fitted in ln v (fit.tsv's scale "log"), 0: linear */
    double start, value;       /* the scene's value, the fitted one */
    double se;                 /* standard error [the key's unit]; INFINITY: not determined */
    double lo95, hi95;         /* the 95 % interval */
    int at_bound;              /* 1: the value sits on the key's range */
} lcebeam_fit_key;
/* Fit the keys `keys` ("KEY[,KEY...]") of sc (copied) to data: the path of a table
 * (is_path = 1) or its text (is_path = 0; messages name it "data"), "# t COL ..." with
 * any of history.tsv's columns, optional sigma_COL columns (docs/fit.md).  jobs: threads
 * for the runs of a Jacobian (< 1: 1); max_runs: the run budget (< 1: the default, 120).
 * Checks as the command line, with its messages: the scene (LCEBEAM_EPARSE), the keys
 * ("--fit: key 'x': reason"), the data ("FILE:LINE: column 'x': reason"; LCEBEAM_EIO
 * when the file cannot be read), enough values ("FILE: N values cannot determine K
 * keys"); a failed run at the start: its solver code, "SCENEFILE: message".
 * LCEBEAM_ENOMEM.  LCEBEAM_OK also when the fit did not converge: see its status. */
LCEBEAM_API int lcebeam_fit_new(const lcebeam_scene *sc, const char *data, int is_path, const char *keys, int jobs,
                                int max_runs, lcebeam_fit **out, char *err, size_t errlen);
LCEBEAM_API void lcebeam_fit_free(lcebeam_fit *f);
/* The keys in the order given; key k (0 <= k < nkeys) into *kr: LCEBEAM_OK or _EARG. */
LCEBEAM_API int lcebeam_fit_nkeys(const lcebeam_fit *f);
LCEBEAM_API int lcebeam_fit_param(const lcebeam_fit *f, int k, lcebeam_fit_key *kr);
/* The correlation matrix of the fitted (scaled) parameters, nkey x nkey row-major
 * (borrowed; NaN where a key is not determined); *nkey gets its order. */
LCEBEAM_API const double *lcebeam_fit_corr(const lcebeam_fit *f, int *nkey);
/* chi2 at the answer (with the noise estimated from the residuals: chi2 = dof), the
 * degrees of freedom (values - keys), the values used, the runs made, the iterations. */
LCEBEAM_API double lcebeam_fit_chi2(const lcebeam_fit *f);
LCEBEAM_API int lcebeam_fit_dof(const lcebeam_fit *f);
LCEBEAM_API int lcebeam_fit_nobs(const lcebeam_fit *f);
LCEBEAM_API int lcebeam_fit_runs(const lcebeam_fit *f);
LCEBEAM_API int lcebeam_fit_iters(const lcebeam_fit *f);
/* How it ended: "converged", "degenerate", "at_bound", "budget" or "stalled" (static). */
LCEBEAM_API const char *lcebeam_fit_status(const lcebeam_fit *f);
/* The warnings (identifiability, noise, bounds, the discretization): how many, message i
 * (borrowed). */
LCEBEAM_API int lcebeam_fit_nwarnings(const lcebeam_fit *f);
LCEBEAM_API const char *lcebeam_fit_warning(const lcebeam_fit *f, int i);
/* The rows of fit_history.tsv, one per data row: columns t, then for each data column
 * COL: COL (the data), COL_model, COL_resid (data - model), COL_sigma (given, or the
 * estimate).  Column j's name (NULL outside); column `name` (borrowed, nrows values;
 * NULL for a name not there). */
LCEBEAM_API int lcebeam_fit_ncols(const lcebeam_fit *f);
LCEBEAM_API long lcebeam_fit_nrows(const lcebeam_fit *f);
LCEBEAM_API const char *lcebeam_fit_column_name(const lcebeam_fit *f, int j);
LCEBEAM_API const double *lcebeam_fit_column(const lcebeam_fit *f, const char *name, long *nrows);

#ifdef __cplusplus
}
#endif

#endif
