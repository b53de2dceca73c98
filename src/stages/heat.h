/* heat.h -- eq. (3) through the thickness of every cross-section, Robin faces (12)-(13),
 * no conduction along S.  Same layer layout as photochem.h (T[i*n_z + j]).
 *
 * Two methods behind one interface, on the same finite-volume discretization in z
 * (heat.c; the steady operator K, SPD tridiagonal, identical for every cross-section):
 *   CN        Crank-Nicolson in time, with L-stable backward-Euler substeps after a
 *             discontinuity of the source (restart = 1: two BE steps of dt/2, the
 *             Rannacher start; monotone, see heat.c; also taken for every step with
 *             dt > rho c_s h/G_b, where CN would let the slowest mode oscillate,
 *             G_b = 1/(dz/(2 k_a) + 1/h_c)); in equal substeps where the split
 *             asks (lce_heat_set_substep: the slow mode's error, second order in dt);
 *   TWO-SCALE the lumped model with the quasi-steady profile added back: the slow,
 *             near-uniform mode (the mean T_m) integrated exactly over the step,
 *             every faster mode slaved to the source,
 *               T(z, t) = T_m(t) + theta_qs(z; H(t), T_m(t)),
 *             theta_qs the solution of K theta = b(H) - a c with mean(theta) = T_m - T_env
 *             and a = rho c_s dT_m/dt (the discrete -k_a theta'' = H - a with the Robin
 *             faces).  Drops only the transient of the faster modes (heat.c: relative
 *             error <= t_diff Gamma J/pi^2 of the through-thickness profile, and
 *             e^{-pi^2 tau/t_diff} of a source jump tau after it), so it keeps the
 *             thermal spontaneous curvature (eq. 11).  t_diff = rho c_s h^2/k_a.
 *
 * heat_model = cn: CN for every step.  heat_model = lumped: TWO-SCALE for every step.
 * heat_model = auto: TWO-SCALE where its bound holds -- lag = t_diff Gamma J/pi^2
 * (+ 1/tau with decay) <= 1e-4 of the profile, Biot h_c h/k_a <= 0.1, inertia = off --
 * and for each step at least 2 t_diff after the last source jump (light switch, t = 0:
 * the transient is then below 3e-9 of the jump); CN otherwise.  The choice reads the
 * steps actually taken (the dt and restart of each lce_heat_step call), never the dt
 * setting.  The relative bound 1e-4 keeps the tip within 1e-4 L even if all of its
 * deflection (at most L) were thermal.
 */
#ifndef LCE_HEAT_H
#define LCE_HEAT_H

#include "lce_state.h"
#include "linalg.h"
#include "params.h"

typedef struct {
    int n_cs, n_z;
    int lumped;                /* 1: TWO-SCALE used where allowed (heat_model = lumped,
                                  or auto with the criterion met); 0: CN only */
    int qs_step;               /* method of the last lce_heat_step call: 1 TWO-SCALE, 0 CN */
    double dz;
    double t_diff;             /* rho c_s h^2/k_a [s] */
    double lag;                /* t_diff (Gamma J + decay/tau)/pi^2 [-] (TWO-SCALE bound) */
    double Bi;                 /* h_c h/k_a */
    double since_jump;         /* time from the last source jump to the accepted state [s] */
    double since_jump_cur;     /* the same at the end of the step last computed */
    double *T_n;               /* T at the start of the step (accepted) [K] [n_cs*n_z] */
    double *T;                 /* T at the end of the step */
    double *rhs;               /* private: right-hand sides [n_cs*n_z] */
    double *loss;              /* heat lost through both faces during the last step, per
                                  unit face area [J/m^2], per cross-section [n_cs]; computed
                                  with the scheme's own face fluxes, so that exactly
                                  rho c_s sum_j (T - T_n)_j dz = dt sum_j H_j dz - loss */
    /* private: M(dt/2) = rho c_s/(dt/2) I + K factored, for two recent dt (CN with dt
     * and the BE half steps of a restart share it; alternating dt does not refactor) */
    lce_sptri *A;              /* slot 0 */
    double dt_factored;        /* the dt slot 0 belongs to (0: none) */
    lce_sptri *A2;             /* slot 1 */
    double dt_factored2;
    int slot_last;             /* slot used by the last step */
    double G_b;                /* boundary conductance: half cell in series with h_c [W/(m^2 K)] */
    double *qs;                /* private: TWO-SCALE constants (heat.c) [5 n_z + 2] */
    const lce_params *p;
    long n_factor;             /* factorizations over the run (summary.tsv) */
    long n_acc_qs, n_acc_cn;   /* accepted steps taken with TWO-SCALE / CN */
    double x_sub;              /* CN substeps: largest (dt/m) 2 G_b/(rho c_s h) per substep
                                  (lce_heat_set_substep; INFINITY: one step) */
} lce_heat;

/* T = T_0 everywhere; all memory is taken here.  NULL on failure, with the reason in *rc
 * if rc is not NULL: LCE_EARG (bad sizes or parameters) or LCE_ENOMEM. */
lce_heat *lce_heat_alloc(const lce_params *p, int n_cs, int *rc);
void lce_heat_free(lce_heat *ht);

/* Advance from T_n to T over dt with the heat source H (layer and time average over the
 * step, [W/m^3], n_cs*n_z) and H1, the source at the end of the step (the profile of
 * TWO-SCALE follows it; NULL: H).  `restart` = 1 when the source jumped at the start of
 * this step (light switch, first step): the step is then damped (no CN ringing): with
 * H >= 0 and T_n >= T_env it guarantees T_env <= T <= the steady state of max(H).  May
 * be called many times for one step; it always restarts from T_n.  LCE_OK, LCE_ENAN,
 * LCE_EARG (dt <= 0) or LCE_ELAPACK. */
int lce_heat_step(lce_heat *ht, double dt, const double *H, const double *H1, int restart);

/* CN's time error on the slowest, near-uniform mode (rate lambda_min <= 2 G_b/(rho c_s h))
 * is second order in x = dt 2 G_b/(rho c_s h) and the controller does not see it (split.c:
 * its estimate reads the strain moments' third differences): set by the split from tol
 * (split_tol.c), every CN step is taken in the fewest equal substeps with x <= x_sub,
 * the source held.  x_sub <= 0: one step (the default). */
void lce_heat_set_substep(lce_heat *ht, double x_sub);

/* Accept the step: T_n <- T. */
void lce_heat_accept(lce_heat *ht);

/* The arrays carried from step to step (lce_state.h): T, the time since the last source
 * jump, the cached factorizations and the counters.  Pointers into ht. */
void lce_heat_state(lce_heat *ht, lce_state *st);

/* The thermal curvature's expected n_z error on a free tip, in units of L (heat.c: a
 * measured model); 0 with effects = chemical. */
double lce_heat_nz_tip_error(const lce_params *p, int n_z);
/* Its scale: the quasi-steady thermal spontaneous curvature at n_c = 0 under J with
 * insulated faces, kappa_th0 [1/m] (heat.c). */
double lce_heat_kappa_th0(const lce_params *p);

/* Warnings (lce_warn.h): n_z coarse for the thermal curvature; heat_model = lumped forced
 * where the two-scale bound fails. */
void lce_heat_warnings(const lce_heat *ht, lce_warnings *w);

/* The model in force, for summary.tsv ("crank-nicolson", "two-scale", "two-scale +
 * crank-nicolson near source jumps" with the accepted step counts). */
int lce_heat_describe(const lce_heat *ht, char *buf, size_t len);

/* The semi-discrete heat equation both methods integrate (heat.c), for the stability
 * analysis: rho c_s d(theta)/dt = -K theta + bw .* H per cross-section, theta = T - T_env
 * [K], K symmetric positive definite tridiagonal with diagonal d[n_z] and off-diagonal
 * e[n_z - 1] [W/(m^3 K)] (the faces through the boundary conductance G_b), bw[n_z] the
 * source weights (1 inside, 1 - G_b dz/(6 k_a) in the face cells).  CN's fixed point and
 * the two-scale model's steady state are K theta = bw .* H.  Allocates nothing. */
void lce_heat_operator(const lce_params *p, int n_z, double *d, double *e, double *bw);

#endif
