/* split_impl.h -- private state of the coupled solver (split*.c; tests may include it).
 * Other modules and main.c use the accessors of split.h. */
#ifndef LCE_SPLIT_IMPL_H
#define LCE_SPLIT_IMPL_H

#include "heat.h"
#include "metrics.h"
#include "photochem.h"
#include "rod.h"
#include "split.h"

typedef struct split_shade split_shade;   /* shadow = on: split_shade.c */

/* The time loop's own state (lce_split_run), kept here so that a checkpoint holds it:
 * the step it will try next, the next output, shape and light-switch times and their
 * counters, the restart flag.  started = 0: a new run (lce_split_run sets it up and
 * writes the rows of t = 0); 1: resumed from a checkpoint. */
typedef struct {
    int started;
    int restart;              /* the next step starts after a source jump */
    double dt_try;            /* the step to try next [s] */
    double t_out, t_shape, t_sw; /* next output, shape and light-switch times [s] */
    long k_out, k_shape;      /* t_out = k_out dt_out, t_shape = k_shape dt_shape */
    double wall_before;       /* wall_s of the runs this one continues [s] */
    double ckpt_every;        /* wall time between checkpoints [s] (default 1) */
} split_ctl;

/* lce_split_run_at's request: the times at which rows go to fn, the next one's index. */
typedef struct {
    const double *t;
    int n, k;
    lce_split_row_fn fn;
    void *ctx;
} split_at;

struct lce_split {
    const lce_params *p;      /* = &pc */
    lce_params pc;            /* the caller's parameters with the chosen discretization */
    char chosen[448];         /* what lce_split_choose chose and why */
    int n_s, n_z;
    int nq;                   /* cross-sections per element: 1 midpoint, 2 Gauss points */
    int n_cs;                 /* nq * n_s cross-sections feeding the rod */
    int n_all;                /* n_cs + 1 probe section (index n_cs) */
    int use_heat;             /* heat stage runs (effects != chemical) */
    double *S;                /* nodes [n_s+1] */
    double *S_cs;             /* cross-section positions [n_all] */
    double *lit;              /* lit fraction of each cross-section's share [n_all] */
    int probe_e;              /* element holding the probe, and its local coordinate */
    double probe_xi;
    lce_photo *ph;
    lce_heat *ht;             /* NULL when the heat stage is not modeled */
    lce_rod *rod;
    split_shade *shd;         /* NULL when shadow = off */
    double *theta0, *theta1;  /* angle at the cross-sections, start / end of step */
    double *th_new;           /* the angle the rod returned in this split iteration */
    double *Js0, *Js1;        /* entering intensity */
    signed char *face0, *face1;
    double *eps_cs, *kap_cs;  /* strain moments per cross-section [n_all]; the first
                               * n_cs are the rod's input */
    double *lam_it, *kap_it;  /* rod stretch / curvature of the previous split iteration */
    double *kin_prev, *ein_prev; /* the rod's inputs of the previous split iteration [n_cs] */
    double *theta_prev;       /* theta0 of the previous step, for the first guess [n_all] */
    int have_prev;
    double *y_new, *y_hist;   /* error-estimator vectors [ny], history [3*ny] */
    double *a_old;            /* accelerations at the start of the step [2*(n_s+1)] */
    double t_hist[3];
    int n_hist, ny;
    double t, dt_prev;
    int last_split_iters;
    lce_split_stats st;
    split_ctl ctl;
    split_at at;              /* n = 0 but in lce_split_run_at */
    /* the quasi-static step ceiling that follows the kinetics (issue 21 item 3): dt_cap >
     * 0 (the scene's dt) where tol lowered dt for the cis kinetics with adapt = on; dt_ceil
     * the ceiling now (from the last step's rate; in the checkpoint, so a continued run
     * is bit-identical to an uninterrupted one) */
    double dt_cap, dt_ceil;
    /* the run folder's tables (history, shapes, profiles) while lce_split_run_ex writes
     * them: open across the calls of a run advanced in pieces, closed when it ends */
    lce_table run_tab[3];
    /* what failed last: stage name, time, residual */
    lce_warnings warn;        /* settings or discretization the user should know about */
    const char *fail_stage;
    double fail_t, fail_res;
    /* the final window of a dynamic run and its analysis (split_window.c) */
    lce_osc_rec *win;         /* NULL when quasi-static */
    lce_osc osc;
    int osc_rc;               /* LCE_OK once a complete run was analyzed */
    /* decay = off: the bound on what the dropped relaxation changes (split_decay.c);
     * NULL with decay = on */
    double *dcy_v, *dcy_l;    /* upper, lower bound on n_c,off - n_c,on per layer [n_cs*n_z] */
    double *dcy_T;            /* bound on the mean temperature's change [n_cs] [K] */
    double *dcy_Q;            /* the last step's bound on int |dH| dz [n_cs] [W/m^2] */
    double *dcy_D;            /* scratch [6 n_z] */
    double dcy_max, dcy_max_chem, dcy_max_heat, dcy_max_t;   /* largest bound so far (m or Pa) */
};

/* split_shade.c: the beam's shape carried from the rod to the light's shading function.
 * alloc: LCE_OK or LCE_ENOMEM (free undoes a partial alloc); start/end: lit * unshaded
 * share per cross-section [n_all] at the start of the step / at the end (first = the
 * first split iteration: the shape extrapolated from the last two accepted ones, else
 * the rod's iterate); accept: after lce_rod_accept. */
int lce_split_shade_alloc(lce_split *s);
void lce_split_shade_free(lce_split *s);
const double *lce_split_shade_start(const lce_split *s);
const double *lce_split_shade_end(lce_split *s, int first, double dt, int restart);
void lce_split_shade_accept(lce_split *s);
/* its state (lce_state.h): the accepted shape and the one before, the last lit shares */
void lce_split_shade_state(lce_split *s, lce_state *st);

/* split_window.c */
int lce_split_window_alloc(lce_split *s);      /* LCE_OK or LCE_ENOMEM */
void lce_split_window_free(lce_split *s);
void lce_split_window_record(lce_split *s);    /* with every history row */
void lce_split_window_finish(lce_split *s);    /* after a complete run */
/* The osc_* lines into buf (like snprintf; 0 when there are none). */
int lce_split_window_summary(const lce_split *s, char *buf, size_t len);

/* split_decay.c (decay = off; with decay = on all do nothing).  alloc: LCE_OK or
 * LCE_ENOMEM; step: after an accepted step, before lce_photo_accept (it reads n_c at
 * both ends of the step); finish: the warning after the run; bound: the largest bound
 * over the steps taken in the scene's unit (L; clamped-clamped: of the final stress),
 * its cis and heat parts and the target it is held to. */
int lce_split_decay_alloc(lce_split *s);
void lce_split_decay_free(lce_split *s);
void lce_split_decay_step(lce_split *s, double dt);
void lce_split_decay_finish(lce_split *s);
double lce_split_decay_bound(const lce_split *s, double *chem, double *heat, double *target);
void lce_split_decay_state(lce_split *s, lce_state *st);

#endif
