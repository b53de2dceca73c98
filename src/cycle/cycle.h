/* cycle.h -- periodic orbits of the dynamic model under steady light, computed directly
 * (issue 24): shooting on (state, T) with a phase condition, Floquet multipliers, and
 * branches of cycles in a key by pseudo-arclength continuation.  Above split, beside
 * stability: it drives lce_split_step/accept and reads/writes the solver's state through
 * lce_split_state (the list the checkpoints use); no stage calls it.  It never prints.
 *
 * The period map (docs/cycle.md).  N steps of the program's own staggered step, each
 * dt = T/N (N fixed per solve, chosen from the scene's dt: N = round(T0/dt)), from the
 * state x under steady light:  P(x, T) = (split step with dt = T/N)^N x.  x is every
 * double of lce_split_state that the step carries and changes (the split's angles and
 * strain moments, the rod's accepted configuration, velocities, accelerations, forces,
 * predictor history, the photochemistry's n_c and caches), each array scaled by its
 * largest magnitude; counters, clocks, the time and the energy ledger's running sums are
 * not unknowns (they are reset to the same template before every map).  The cycle:
 *     P(x, T) - x = 0,     c0 . (x - x0) = 0   (phase: the hyperplane through the start
 *                                               x0 normal to the flow c0 there)
 * solved by Newton-Krylov: GMRES on the bordered Jacobian [dP/dx - I, dP/dT; c0, 0],
 * whose products are finite differences of the period map (one map each).  Almost every
 * direction contracts over a period (the rod's high modes, the photochemistry's
 * relaxation), so dP/dx - I is close to -I on most of the space and GMRES needs about as
 * many products as there are multipliers not near 0.
 * Floquet multipliers: Arnoldi on dP/dx at the converged orbit (difference products),
 * the Ritz values sorted by modulus; the one nearest 1 is the phase direction (checked:
 * also |dP/dx f - f|/|f| for the flow f), the cycle is stable when every other one has
 * modulus < 1.
 * Units: T [s], frequencies [Hz], the tip in m.
 */
#ifndef LCE_CYCLE_H
#define LCE_CYCLE_H

#include <stddef.h>

#include "lce_state.h"
#include "params.h"

#define LCE_CYCLE_NMU 12   /* multipliers kept */

typedef struct {
    int n_steps;           /* N steps a period; 0: round(T0 / p->dt) */
    double t_warm;         /* time run before the first Newton step [s] (default 1) */
    double tol;            /* Newton: max-norm of the scaled residual (default 1e-6: the
                            * period map is noisy at ~1e-6, the staggered iteration
                            * ending at split_tol; docs/cycle.md) */
    int newton_max;        /* default 40 */
    int krylov_max;        /* GMRES products per Newton step (default 60) */
    int arnoldi;           /* Arnoldi dimension for the multipliers (default 20; 0 none) */
    double fd_eps;         /* difference step, scaled norm (default 1e-5) */
    double amp_min;        /* below this tip amplitude [m] the start counts as decayed to
                            * the equilibrium (default 1e-3 of the start's, at least 1e-9) */
} lce_cycle_opts;

typedef struct {
    double T, freq;        /* period [s], 1/T [Hz] */
    double dt;             /* T/N [s] */
    int n_steps;
    double tip_amp, tip_mean;        /* tip y: (max - min)/2, (max + min)/2 over the orbit,
                                      * the extremes refined by the parabola through the
                                      * three steps around each [m] */
    double tip_x_mean;               /* mean of the orbit's samples [m] */
    double residual;       /* max-norm of the scaled P(x, T) - x at the end */
    double phase;          /* c0 . (x - x0) / (|c0| |x|) at the end */
    int newton_iters, maps;          /* Newton steps; period maps (all uses) */
    int krylov;            /* GMRES products, all Newton steps */
    double t_warm;         /* the warm-up's length [s] */
    int unknowns;          /* length of x */
    int n_mu;              /* multipliers found (<= LCE_CYCLE_NMU): the trivial one first
                            * (the Rayleigh quotient on the flow), then the others by
                            * modulus, descending */
    double mu_re[LCE_CYCLE_NMU], mu_im[LCE_CYCLE_NMU];
    int i_trivial;         /* index of the one taken as the phase direction */
    double trivial_err;    /* |mu_trivial - 1| */
    double flow_err;       /* |dP/dx f - f| / |f|, f the flow at x */
    int n_ringing;         /* multipliers within 0.2 of -1 with rho_inf = 1: the energy-
                            * conserving step's neutral period-2 ringing (a factor -1 a
                            * step; the angles do not carry it), not judged */
    double mu_max;         /* largest modulus but the trivial one and the ringing */
    double mu_check;       /* |mu_max - mu_max with a tenth of the difference step| */
    int stable;            /* mu_max < 1; -1 undetermined: |mu_trivial - 1| > 0.02 or
                            * mu_check > 0.01 max(1, mu_max), the multipliers failing
                            * their own checks (docs/cycle.md) */
    double W_light, W_diss;          /* the light's work and the dissipation over one period [J] */
} lce_cycle_result;

typedef struct lce_cycle lce_cycle;

void lce_cycle_defaults(lce_cycle_opts *o);

/* Whether the computation applies to the validated p: LCE_OK, or LCE_EPARSE with one line
 * in err naming the key and why (what lce_stab_applies refuses: pulsed light, decay =
 * off under light, inertia = off; and adapt = on: the period map needs fixed steps). */
int lce_cycle_applies(const lce_params *p, char *err, size_t errlen);

/* Set up for p (kept by pointer; must outlive c) with options o (NULL: defaults).  NULL
 * with *rc = LCE_ENOMEM or LCE_EARG (p cannot be discretized). */
lce_cycle *lce_cycle_alloc(const lce_params *p, const lce_cycle_opts *o, int *rc);
void lce_cycle_free(lce_cycle *c);

/* The start: a time run from the scene's initial state for o->t_warm with dt = T0/N, T0 =
 * 2 pi / omega0 (omega0 [rad/s]: the Hopf frequency from stability, or <= 0: the rod's
 * first bending mode, lce_split_omega1), then the period measured between the run's
 * last upward crossings of the mean tip y (when it has two).  The state at the end is
 * x0.  LCE_OK, or a split failure code (err says which stage at what time). */
int lce_cycle_warm(lce_cycle *c, double omega0, char *err, size_t errlen);
/* The start from a saved state: the arrays of a checkpoint (lce_split_state's names) as
 * restored into lce_cycle_state_list, then T0 = 2 pi / omega0 (see above). */
int lce_cycle_start_state(lce_cycle *c, double omega0, int (*restore)(void *ctx, lce_state *st),
                          void *ctx, char *err, size_t errlen);

/* The start from the solved cycle prev of another value of a key (continuation): its
 * state and period, three periods of this scene's steps from there (to tell the moving
 * and the ringing components).  The two must have the same discretization.  LCE_OK,
 * LCE_EARG (not solved, another state layout; err) or a split failure code. */
int lce_cycle_start_from(lce_cycle *c, const lce_cycle *prev, char *err, size_t errlen);
/* Newton-Krylov from the start.  LCE_OK; LCE_ENEWTON when it did not converge (err: the
 * residual reached, whether it diverged) or the start decayed to the equilibrium (err
 * says so: raise the key above its critical value, or t_warm shorter); a split failure
 * code when a map failed. */
int lce_cycle_solve(lce_cycle *c, char *err, size_t errlen);
/* The multipliers of the solved orbit (Arnoldi, o->arnoldi products).  LCE_OK or
 * LCE_ELAPACK / a split failure code. */
int lce_cycle_floquet(lce_cycle *c, char *err, size_t errlen);
void lce_cycle_get(const lce_cycle *c, lce_cycle_result *r);

/* One period from the solved orbit's state, calling row(ctx, v) with history.tsv's
 * columns (lce_split_history_cols) for the start and after each of the N steps, t from 0.
 * LCE_OK or a split failure code. */
int lce_cycle_orbit(lce_cycle *c, void (*row)(void *ctx, const double *v), void *ctx);

/* The solved state (unscaled) and its length, and the period; for tests.  Writing into
 * the array (then lce_cycle_map) is allowed. */
double *lce_cycle_x(lce_cycle *c, int *n, double *T);
/* One period map from x [n] (unscaled) with period T into Px [n].  LCE_OK or a split
 * failure code. */
int lce_cycle_map(lce_cycle *c, const double *x, double T, double *Px);
/* A time run of k periods' worth of steps dt = T/N from x, recording the tip y after each
 * step into tip[k*N] (may be NULL).  LCE_OK or a split failure code. */
int lce_cycle_run(lce_cycle *c, const double *x, double T, int periods, double *tip);

/* ---- branches (cycle_branch.c) ----------------------------------------------------- */

#define LCE_CYCLE_MAXPT 256
#define LCE_CYCLE_MAXEV 16

typedef struct {
    double key;
    lce_cycle_result r;
} lce_cycle_point;

typedef struct {
    double key;            /* located by linear interpolation of the test function */
    int kind;              /* 1 fold (a real multiplier through +1), -1 period doubling
                            * (through -1), 2 torus (a complex pair through |mu| = 1) */
    double freq;           /* [Hz], interpolated */
    int after;             /* index of the branch point past it */
} lce_cycle_event;

typedef struct {
    char key[64];
    double lo, hi;
    double ds;             /* first step in the key's unit (default (hi - lo)/16) */
    double ds_min, ds_max; /* default ds/64, 4 ds */
    int max_points;        /* default 64 */
} lce_cycle_branch_opts;

typedef struct {
    int n;
    lce_cycle_point pt[LCE_CYCLE_MAXPT];
    int n_ev;
    lce_cycle_event ev[LCE_CYCLE_MAXEV];
    double hopf_key, hopf_freq;      /* from stability (NAN: none in [lo, hi]) */
    int maps;                        /* period maps, all points */
    char note[256];                  /* why it stopped early (empty: reached the end) */
} lce_cycle_branch;

void lce_cycle_branch_defaults(lce_cycle_branch_opts *o);
/* Pseudo-arclength continuation of the cycle in key from lo to hi (file cycle_branch.c):
 * the first point at lo, or just above the Hopf point when stability finds one in
 * [lo, hi]; every point with its multipliers; events located between points.
 * p is not changed.  LCE_OK (b->note says when it stopped before hi); LCE_EPARSE for a
 * bad key or range (err); the first point's failure code otherwise. */
int lce_cycle_continue(const lce_params *p, const lce_cycle_opts *o, const lce_cycle_branch_opts *bo,
                       lce_cycle_branch *b, char *err, size_t errlen);

#endif
