/* split.h -- the staggered step and the time loop.
 *
 * Each step [t, t+dt]: (1) light + photochemistry (explicit: Beer-Lambert marching and
 * the analytic n_c update), (2) heat (Crank-Nicolson or the lumped model, heat.h; not
 * modeled with effects = chemical), (3) rod (the method of its table, rod.h: a closed
 * form, quasi-static Newton, or the energy-conserving Newmark step when inertia = on).  The three exchange theta (rod -> light), H (photochemistry -> heat),
 * and the strain moments <eps_p>, (A/I)<-z eps_p> (photochemistry + heat -> rod) through
 * arrays owned here.  The split is iterated inside the step until the largest change
 * of element curvature and stretch between two iterations falls below split_tol
 * (relative), or the angle fed to the light reproduces itself to split_tol.
 * Steps land on every light switch, output time and shape time; with adapt = on the
 * step follows a local error estimate (rtol/atol), otherwise it is dt.
 */
#ifndef LCE_SPLIT_H
#define LCE_SPLIT_H

#include <signal.h>

#include "lce_state.h"
#include "lce_warn.h"
#include "metrics.h"
#include "output.h"
#include "params.h"

typedef struct {
    long steps, rejected_steps, split_iters, newton_iters;
    long rod_calls;                        /* rod solves (split passes that reached it) */
    long rejected_error, rejected_solver;  /* by the error test / by a failed stage */
    int split_iters_max;                   /* most split iterations of one step */
    double dt_min_used, dt_max_used;       /* over accepted steps [s] */
    double dt3_sum;                        /* sum of dt^3 over accepted steps [s^3] */
    double wall_s;                         /* time loop only, output excluded [s] */
    double t_photo, t_heat, t_rod, t_out;  /* time per stage [s] */
    long shaded_steps;                     /* shadow = on: accepted states with a shadow */
    double shaded_max;                     /* largest shaded share of the lit length */
} lce_split_stats;

/* The coupled solver's state (private: split_impl.h, which tests may include). */
typedef struct lce_split lce_split;

/* Build the mesh, the stages and the initial state for the validated parameters p (kept
 * by pointer: p must outlive the solver).  All memory of the run is taken here.  NULL on
 * failure, with the reason in *rc if rc is not NULL: LCE_ENOMEM (no memory; everything
 * taken so far is released) or LCE_EARG (p cannot be discretized: the mesh cannot put
 * nodes on the lit edges, or a stage refused its parameters).  *rc = LCE_OK on success.
 * The solver runs on its own copy of p with the discretization lce_split_choose picks
 * (lce_split_params). */
lce_split *lce_split_alloc(const lce_params *p, int *rc);

/* The discretization chosen from p->tol (split_tol.c): out = in with n_z and (quasi-static
 * clamped-free, uniform mesh) n_s raised to what the variant needs, and (quasi-static,
 * decay = on) dt lowered to the step the cis kinetics need, unless set on the
 * command line (line_of < 0; then a warning into w, may be NULL, when coarse).  A line
 * saying what was chosen and why into buf.  lce_split_alloc calls it on its own copy of
 * p.  Allocates one photochemistry column, freed before it returns.  LCE_OK, or
 * LCE_ENOMEM (buf is truncated to fit). */
int lce_split_choose(const lce_params *in, lce_params *out, lce_warnings *w, char *buf, size_t len);
/* The a-priori turning bound of a quasi-static clamped-free beam [rad] that n_s is chosen
 * from (-1: no memory for its column), and the tip error model [L] of n_s uniform elements of
 * a method of order p (4: the closed form, 2: Newton) for p's variant, from the parts of that
 * bound, the light's grazing and shadow (split_tol.c; -1: no memory). */
double lce_split_turning(const lce_params *p);
double lce_split_ns_error(const lce_params *p, int n_s, int order);
/* The time-step error model of a quasi-static run with decay = on (0 where it has none):
 * clamped-free KT_TIP theta_ch dt^2 Gamma J (Gamma J + 1/tau) [L], theta_ch the light's
 * part of the turning bound [rad]; clamped-clamped KT_STRESS dt^2 Gamma J (Gamma J + 1/tau)
 * [of the saturation stress]. */
double lce_split_dt_error(const lce_params *p, double dt, double theta_ch);
/* The quasi-static step ceiling after a step whose kinetics moved n_c at most at rate
 * [1/s] (split_tol.c): dt_base/sqrt(3) (Gamma J / rate)^(1/3), within [dt_base/sqrt(3),
 * cap]; dt_base is tol's fixed ceiling, cap the scene's dt. */
double lce_split_dt_follow(const lce_params *p, double dt_base, double rate, double cap);
/* The heat stage's CN substep bound x_sub (heat.h) from p->tol: the measured stress error
 * KH_STRESS x_sub^2 [of the saturation] within tol/4 (split_tol.c); 0 (none) for tol = 0. */
double lce_split_heat_xsub(const lce_params *p);
/* Dynamics (inertia = on; split_tol.c): the first bending mode's angular frequency w1
 * [rad/s] (Rayleigh, with the tip mass: 1.5 % above the exact clamped-free one;
 * clamped-clamped 22.37 sqrt(EI/(rho A))/L^2); the period errors of trapezoid-family steps
 * ((w1 dt)^2/12, lengthening) and of n_s linear elements on a uniform mesh (0.1221/n_s^2,
 * shortening); the a-priori bound of the free vibration's amplitude [L] (-1: no memory for
 * its column); whether tol chooses (or, for keys set on the
 * command line, judges) the step and the elements: inertia = on, tol > 0, clamped-free,
 * uniform mesh, adapt = on or set on the command line; and what tol/2 asks for, half to
 * the steps and half to the elements. */
double lce_split_omega1(const lce_params *p);
double lce_split_period_steps(const lce_params *p, double dt);
double lce_split_period_elements(int n_s);
double lce_split_vib_amplitude(const lce_params *p);
int lce_split_vib_applies(const lce_params *p);
void lce_split_vib_needs(const lce_params *p, double amp, double *dt, int *n_s);
void lce_split_free(lce_split *s);
/* The parameters in force (the copy with the chosen discretization). */
const lce_params *lce_split_params(const lce_split *s);

/* One staggered step from the accepted state at lce_split_time(s) to that + dt (not
 * accepted yet).  restart = 1 right after a light switch or at t = 0.  LCE_OK, or a
 * failure code with the failure recorded (lce_split_failure; stages are then reset to the
 * accepted state). */
int lce_split_step(lce_split *s, double dt, int restart);
/* Accept the computed step. */
void lce_split_accept(lce_split *s, double dt);

/* Run to t_end writing the history/shapes/profiles tables into the run folder `out`
 * (output.h: under their partial names; lce_out_finish commits them).  `stop` (may be
 * NULL) is polled every step: when it becomes non-zero the run ends with LCE_EINTR.
 * `progress` (may be NULL) is called about every 0.25 s of wall time. */
typedef void (*lce_progress_fn)(void *ctx, double t, double t_end, long steps, double wall_s);
int lce_split_run(lce_split *s, lce_out *out, volatile sig_atomic_t *stop,
                  lce_progress_fn progress, void *ctx);

/* The run in memory, for the fit: no folder, no tables, no checkpoint.  The steps land
 * exactly on each of times[0..n) (increasing, in [0, t_end]) besides the run's own events
 * (output times, light switches: the same steps a run takes, each cut where a time falls
 * inside it), and at each fn(ctx, i, row) gets row i with the values of history.tsv's
 * columns (lce_split_history_col).  The run stops at the last of the times.  Only on a
 * new solver (not after lce_split_run).  LCE_OK; LCE_EARG (times not increasing or
 * outside [0, t_end], n < 1, a used solver); a failure of lce_split_run. */
typedef void (*lce_split_row_fn)(void *ctx, int i, const double *row);
int lce_split_run_at(lce_split *s, const double *times, int n, lce_split_row_fn fn, void *ctx,
                     volatile sig_atomic_t *stop);
/* history.tsv's columns: how many, and the name of column i (NULL outside). */
int lce_split_history_ncol(void);
const char *lce_split_history_col(int i);
/* The same time loop with every option (lce_split_run is it with out, stop, progress):
 *   out      the run folder, or NULL: no files (no tables, no checkpoints); shape times
 *            stay events where steps land, so the history is the same either way;
 *   stop     as above; cancel (may be NULL) is polled the same way, atomically (another
 *            thread may set it), and ends the run with LCE_EINTR before the next step;
 *   row      (may be NULL) called with each history row as it is made (n values in the
 *            order of lce_split_history_col), after it went to the table;
 *   t_until  return LCE_OK after the first accepted step that reaches t_until (>= it,
 *            within 1e-9 of a step) when that is before t_end; the next call goes on
 *            with the very steps an uninterrupted run takes (INFINITY: to t_end).
 *            Only the call that reaches t_end (or fails) finishes the run (the
 *            oscillation metrics, the period and decay warnings). */
#include <stdatomic.h>
typedef void (*lce_row_cb)(void *ctx, const double *v, int n);
typedef struct {
    lce_out *out;
    volatile sig_atomic_t *stop;
    const atomic_int *cancel;
    lce_progress_fn progress;
    void *ctx;
    lce_row_cb row;
    void *row_ctx;
    double t_until;
} lce_split_run_opts;
int lce_split_run_ex(lce_split *s, const lce_split_run_opts *o);
/* The most history rows a run of p from t = 0 to t_end makes. */
long lce_split_history_rows_max(const lce_params *p);

/* The state as named arrays (lce_state.h: the split's, the time loop's and every
 * stage's), for checkpoints: pointers into s, valid until the next step. */
void lce_split_state(lce_split *s, lce_state *st);

/* history.tsv's columns: their names (*cols) and count; and one row of them for the
 * accepted state into v (count doubles), dt the step that led to it (0 at the start).
 * For the cycle module's cycle_history.tsv. */
int lce_split_history_cols(const char *const **cols);
void lce_split_history_values(const lce_split *s, double dt, double *v);

/* Wall time between the checkpoints lce_split_run writes at output times (default 1 s;
 * 0: at every output time).  The last one, at the end of the run, is always written. */
void lce_split_set_checkpoint_every(lce_split *s, double seconds);

/* After a checkpoint was read into lce_split_state's arrays: the run goes on from its
 * time with the parameters of s, which may differ from those of the checkpointed run
 * (`was`) only in t_end, dt_out, dt_shape (checked by the caller): lce_split_run then
 * continues the time loop where it stopped, writing no rows for the state it starts
 * from.  LCE_OK, or LCE_EARG when t_end is not beyond the checkpoint's time. */
int lce_split_resume(lce_split *s, const lce_params *was);

/* summary.tsv text: every parameter, what was modeled, the discretization, counters. */
int lce_split_summary(const lce_split *s, int status, char *buf, size_t len);

/* ---- accessors ------------------------------------------------------------------------ */

/* Time of the accepted state [s]. */
double lce_split_time(const lce_split *s);
/* The counters of the run so far (copied into *st). */
void lce_split_get_stats(const lce_split *s, lce_split_stats *st);
/* What failed last (after a failed lce_split_step or lce_split_run): the stage's name
 * ("photochemistry", "heat", "strain moments", "rod", "split iteration", "error
 * control", "output", "interrupted"; NULL if nothing failed), the time it was stepping
 * to [s] and its residual (NAN where the stage has none).  Any pointer may be NULL. */
void lce_split_failure(const lce_split *s, const char **stage, double *t, double *residual);
/* After a failed run: which setting to change, one clause of text for the message and
 * summary.tsv's fail_advice (empty when nothing failed).  Read from the failure and the
 * last accepted state: a staggered iteration that cannot converge by its settings names
 * split_max/split_tol; a rod or split failure on elements that turned by more than 0.5 rad
 * each (coarse for Newton and for the light's angle) names n_s with the count for 0.5 rad
 * (and dt in dynamics); otherwise dt (a quarter of it); error control names dt_min and
 * rtol; a NaN names the stage's inputs. */
int lce_split_advice(const lce_split *s, char *buf, size_t len);
/* The angles of the accepted state at the cross-sections [rad]: the rod's n_cs sections,
 * then the probe (*n = n_cs + 1).  Valid until the next step. */
const double *lce_split_section_theta(const lce_split *s, int *n);
/* Warnings about the settings, collected at alloc (lce_warn.h), and at the end of a
 * complete dynamic run one on the period error of the steps taken (split_window.c). */
const lce_warnings *lce_split_warnings(const lce_split *s);

/* ---- the oscillation metrics of a dynamic run (split_window.c) -------------------------
 * Every history row with t >= lce_split_window_from(s) goes into a window held in memory
 * (taken at alloc); after a complete lce_split_run it is analyzed (metrics.h) and
 * summary.tsv gets the osc_* lines.  Quasi-static runs have no window (INFINITY). */
double lce_split_window_from(const lce_split *s);
/* A row of the window that this solver did not compute: a continued run feeds the rows
 * of the existing history.tsv (t, tip_y, E_kin, W_light, W_diss, W_num) from
 * lce_split_window_from(s) up to its restart point, in order, before lce_split_run (rows
 * at or before the last one held are ignored). */
void lce_split_window_row(lce_split *s, double t, double tip_y, double E_kin, double W_light, double W_diss,
                          double W_num);
/* The metrics of the complete run into *m: LCE_OK, or LCE_EARG when there are none
 * (quasi-static, or the run did not complete). */
int lce_split_metrics(const lce_split *s, lce_osc *m);

#endif
