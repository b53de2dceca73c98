/* cycle_impl.h -- private state of the cycle module (cycle*.c; tests may include it). */
#ifndef LCE_CYCLE_IMPL_H
#define LCE_CYCLE_IMPL_H

#include <stddef.h>

#include "cycle.h"
#include "split.h"

#define CYC_NHIST 21   /* history.tsv's columns (lce_split_history_cols) */

struct lce_cycle {
    const lce_params *p;
    lce_cycle_opts o;
    lce_split *s;
    /* the state list's layout: entry k at off[k], len[k] bytes, in a buffer of tot */
    int ne;
    size_t *off, *len, tot;
    unsigned char *tpl;       /* the template: the start's whole state */
    unsigned char *buf, *buf2, *buf3, *buf4, *buf5;
    unsigned char *cmask;     /* per double of the template: carried (not an unknown) */
    int n_carried;
    int ringing;              /* rho_inf = 1: the step rings (cyc_arnoldi) */
    /* the full vector of the multipliers: unknowns and carried doubles, nf of them */
    int nf;
    size_t *foff;
    double *fscale;
    unsigned char *buf6;
    double t_warm;
    /* the unknowns: n doubles at byte offsets uoff[j] of the template, scale[j] */
    int n, nmax;
    size_t *uoff;
    double *scale;
    int N;                    /* steps a period */
    double T;                 /* period [s] */
    int have_start, solved;
    double amp_start;         /* the start's tip half range over its last half period */
    /* vectors (n + 2): scaled state, the phase reference and flow there, P(z), residual,
     * dP/dT, Newton step, scratch */
    double *z, *z0, *c0, *Pz, *r, *b, *w, *t1, *t2, *zbest;
    double *kv, *kh;          /* Krylov basis (n + 2) x (km + 2), Hessenberg and rotations */
    int km;
    double tip_amp, tip_mean, tip_x_mean, W_light, W_diss;
    int maps;
    lce_cycle_result res;
};

/* cycle.c */
int cyc_save(const lce_cycle *c, lce_split *s, unsigned char *buf);
int cyc_restore(const lce_cycle *c, lce_split *s, const unsigned char *buf);
void cyc_get(const lce_cycle *c, unsigned char *buf, double *z);
/* periods maps from the scaled state z with period T on the solver s (the template's
 * layout): P^periods z into Pz (may be NULL), the state after the first step into z1
 * (NULL: not wanted), the tip y after every step into tip (NULL: not wanted). */
int cyc_map_on(lce_cycle *c, lce_split *s, const double *z, double T, double *Pz, double *z1, double *tip,
               int periods);
/* the carried arrays of the state a map just ended in (c->buf) into the template */
void cyc_carry(lce_cycle *c);
/* tip amplitude, mean, work per period of the current (z, T) */
int cyc_figures(lce_cycle *c);

/* cycle_krylov.c: the bordered operator a Newton step solves, its products in y[nb] from
 * x[nb]; the GMRES solve of op(w) = rhs to the relative tolerance eta (LCE_OK; *its the
 * products used); the Arnoldi multipliers of dP/dz at (z, T) on the solver s. */
typedef int (*cyc_op)(lce_cycle *c, void *ctx, const double *x, double *y);
int cyc_gmres(lce_cycle *c, int nb, cyc_op op, void *ctx, const double *rhs, double *w, double eta, int maxit,
              int *its, double *relres);
/* The product dP/dz v by a forward difference from the base P(z) = Pz0 (scaled) on the
 * solver s at period T, into y. */
int cyc_jvp(lce_cycle *c, lce_split *s, const double *z, double T, const double *Pz0, const double *v, double *y);
int cyc_newton(lce_cycle *c, char *err, size_t errlen);
int cyc_arnoldi(lce_cycle *c, char *err, size_t errlen);

#endif
