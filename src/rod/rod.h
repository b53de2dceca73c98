/* rod.h -- extensible planar Kirchhoff rod (eqs. 6-11, Table 1): quasi-static
 * equilibrium or Newmark (average acceleration) dynamics, Newton with an analytic
 * Jacobian in LAPACK band storage, banded LU (linalg.h).
 *
 * Input per cross-section (nq = quad_s of them per element e, between nodes e and e+1,
 * at nq e + q): spontaneous extension eps_bar = <eps_p> and spontaneous curvature
 * kappa_s = (A/I)<-z eps_p>.  The linear-theta element takes their element means; the
 * quasi-static clamped-free closed form with nq = 2 uses them at 4th order along S.
 * Output: nodal shape (x, y, theta), the angle at the cross-sections, element stretch,
 * curvature, internal force f and moment M, energies.  Discretization: see rod.c.
 */
#ifndef LCE_ROD_H
#define LCE_ROD_H

#include "lce_state.h"
#include "linalg.h"
#include "params.h"

#define LCE_ROD_HIST 64         /* Newton residuals kept for the last step */

typedef struct {
    int n_s;                    /* elements; nodes 0..n_s (node 0 clamped) */
    const lce_params *p;
    double *S;                  /* node reference coordinates [m] [n_s+1] */
    /* state at the end of the step being computed (after lce_rod_step) */
    double *x, *y, *theta;      /* nodes [m], [rad] */
    double *theta_q;            /* [nq n_s] angle at the cross-sections [rad] (what the
                                 * light sees: eqs. 14-15) */
    int nq;                     /* cross-sections per element (quad_s) */
    double xi[2];               /* their local coordinates in an element: the midpoint,
                                 * or the 2-point Gauss points 1/2 -+ 1/(2 sqrt 3) */
    double *vx, *vy, *omega;    /* nodal velocities [m/s], [rad/s] (0 when quasi-static) */
    double *ax, *ay, *ang_acc;  /* nodal accelerations [m/s^2], [rad/s^2] (dynamic mode): the
                                 * time integrator's a_{n+1-am} (rho_inf = 1: the step mean) */
    double *fx, *fy;            /* internal force per element [N] (f of eq. 8) */
    double *stretch, *kappa;    /* per element: lambda [-], curvature [1/m] */
    double *M;                  /* per element: bending moment [N m], eq. (11) (dynamic: with
                                 * eta I dkappa/dt; fx, fy likewise with eta A deps/dt) */
    double E_kin, E_el;         /* [J]; E_el from the spontaneous state; E_grav below */
    double E_grav;              /* potential of the dead loads [J]: gravity (m g y, the tip
                                 * mass included) and the tip force (-F . r(L)) */
    /* Energy ledger of the accepted state [J] (updated by lce_rod_accept):
     *   E_kin + E_el + E_grav - (same at t = 0) = W_light - W_diss - W_num.
     * W_light: work of the photo-strains, -int (N d eps_bar + M d kappa_s) dS, by the
     * trapezoid of the elastic forces over each step (and, in dynamics, the jump of
     * E_el when the first inputs meet the initial shape); W_diss: viscous (damping) and
     * Kelvin-Voigt work, each from its own term of the step equations; W_num: the rest,
     * the time integrator's numerical dissipation (0 to the Newton tolerance at
     * rho_inf = 1; quasi-static: the trapezoid's error along the equilibrium path). */
    double W_light, W_diss, W_num;
    double err_coef;            /* dynamic: beta - 1/6 + (am - af)/2 of the time integrator,
                                 * local position error ~ err_coef dt^2 |a_{n+1} - a_n|
                                 * (Zienkiewicz-Xie's beta - 1/6, shifted: generalized-alpha's
                                 * a_n is the acceleration at t_n + (am - af) dt) */
    int newton_iters;           /* Newton iterations = linear solves of the last
                                 * lce_rod_step (all load sub-steps; 0: closed form) */
    long newton_total;          /* over the run */
    double residual;            /* final scaled residual norm of the last step (RMS over
                                 * the rows, rows scaled by their force/moment magnitude) */
    int load_substeps;          /* load increments the last step needed (1: none) */
    int n_hist;                 /* residual norms of the last Newton solve: */
    double res_hist[LCE_ROD_HIST]; /* res_hist[k] at iterate k (the same scaled RMS norm) */
    long n_factor, n_solve;     /* band LU factorizations and solves over the run */
    const char *method;         /* name of the step method chosen at alloc (see below) */
    int order_S;                /* its order of accuracy along S: 4 (order-4 closed form)
                                 * or 2 (linear-theta element) */
    int true_newton;            /* option: 1 = refactor at every Newton iterate (tests);
                                 * 0 (default) = reuse the LU while it contracts */
    void *priv;                 /* private: start-of-step state, band matrix, scratch */
} lce_rod;

/* Step methods (a method table in rod.c, selected once at alloc; name = lce_rod.method):
 *   LCE_ROD_EXACT_CF   quasi-static, clamped-free, no gravity: f = 0 by statics, the
 *                      linear-theta element's solution in closed form (no Newton, no LU),
 *                      2nd order along S ("quasi-static-exact-f0");
 *   LCE_ROD_EXACT_CF4  the same statics with nq = 2: a 4th-order quadrature of eqs.
 *                      (6)-(7), theta quadratic within an element
 *                      ("quasi-static-exact-f0-order4");
 *   LCE_ROD_STATIC     quasi-static Newton on the equilibrium equations;
 *   LCE_ROD_NEWMARK    energy-conserving Newmark step (inertia = on), rho_inf = 1;
 *   LCE_ROD_GALPHA     generalized-alpha on the same element, the scene's rho_inf < 1.
 * LCE_ROD_AUTO picks the first that fits of EXACT_CF4, EXACT_CF, GALPHA, NEWMARK, STATIC
 * (the closed forms also need no tip force). */
typedef enum {
    LCE_ROD_AUTO = 0, LCE_ROD_EXACT_CF, LCE_ROD_STATIC, LCE_ROD_NEWMARK, LCE_ROD_EXACT_CF4,
    LCE_ROD_GALPHA
} lce_rod_method;

/* Allocate for the mesh S[0..n_s] (S[0] = 0, S[n_s] = L, increasing).  The initial state
 * is at rest: straight, or the uniform-curvature arc of tip_angle0 (docs/keys.md; ignored
 * for clamped-clamped, which starts straight).  All memory is taken here.  NULL on
 * failure, with the reason in *rc if rc is not NULL: LCE_EARG (bad mesh or parameters)
 * or LCE_ENOMEM. */
lce_rod *lce_rod_alloc(const lce_params *p, const double *S, int n_s, int *rc);
void lce_rod_free(lce_rod *r);

/* Solve for the state at t + dt from the accepted state at t: equilibrium with the given
 * section values eps_bar, kappa_s [nq n_s] (inertia = off; dt is then unused), or one Newmark step
 * (inertia = on; dt [s]).  May be called many times for one step (staggered iteration);
 * each call restarts from the accepted state, using the last result as Newton's initial
 * guess.  In dynamic mode the very first call also makes the initial accelerations and
 * forces consistent with its eps_bar, kappa_s (release from rest).  Quasi-static calls
 * that fail from the last iterate are retried with load increments from the accepted
 * state.  LCE_OK, LCE_ENEWTON, LCE_ENAN or LCE_ELAPACK (state then unspecified until
 * the next call). */
int lce_rod_step(lce_rod *r, double dt, const double *eps_bar, const double *kappa_s);

/* Replace the initial shape at rest by nodal positions x, y [m] and angles theta [rad]
 * [n_s + 1], node 0 at the clamp (0, 0, 0); the spontaneous state stays eps_bar =
 * kappa_s = 0 and the ledger counts from this shape's energy.  Only before the first
 * lce_rod_step (tests: release from a discrete mode shape).  Dynamic: the forces at
 * release follow from the shape at the first step, as for the arc; quasi-static: it is
 * Newton's first start.  LCE_OK, or LCE_EARG (after a step, node 0 off the clamp, not
 * finite). */
int lce_rod_set_shape(lce_rod *r, const double *x, const double *y, const double *theta);

/* Override the method chosen at alloc (tests: compare the closed form with Newton).
 * LCE_ROD_AUTO restores the default.  LCE_EARG if the method does not fit the scene
 * (EXACT_CF and EXACT_CF4 need quasi-static clamped-free without gravity, EXACT_CF4
 * also nq = 2, NEWMARK inertia = on, STATIC inertia = off).  Call between steps. */
int lce_rod_set_method(lce_rod *r, lce_rod_method m);
/* The order along S of the method lce_rod_alloc would choose for p (4: the order-4
 * closed form, 2: the others), without allocating. */
int lce_rod_default_order(const lce_params *p);

/* Accept the step: the computed state becomes the start of the next one. */
void lce_rod_accept(lce_rod *r);

/* Undo a failed step: the computed state is reset to the accepted one. */
void lce_rod_reject(lce_rod *r);

/* The arrays carried from step to step (lce_state.h): the published state, the iterates
 * and the accepted state, the predictor's history, the inputs, the Newmark data and the
 * band LU Newton reuses.  Pointers into r (the iterates rotate: list them again after
 * each step). */
void lce_rod_state(lce_rod *r, lce_state *st);

/* Shape inside element e (0 <= e < n_s) at local coordinate xi in [0, 1] (S = S_e + xi
 * dS_e) from the element's own interpolation (rod.c): position [m] and angle [rad].
 * For output between the nodes of coarse meshes. */
void lce_rod_shape_at(const lce_rod *r, int e, double xi, double *x, double *y, double *th);
/* The angle alone at xi in element e, by the same interpolation as the cross-section
 * angles theta_q (for other sections: the probe). [rad] */
double lce_rod_theta_at(const lce_rod *r, int e, double xi);

/* --- Access to the discrete equations (tests, diagnostics) ---------------------------
 * The unknown vector u (scaled: lengths by L, forces by EI/L^2) holds per node i
 * x_i, y_i, theta_i at 5i..5i+2 and per element e fx_e, fy_e at 5e+3, 5e+4. */
int lce_rod_n_unknowns(const lce_rod *r);

/* The time integrator's own prediction of the angles at t + dt from the accepted state,
 * where its accelerations are smooth (dynamic, rho_inf < 1: theta + dt omega + dt^2
 * alpha_n / 2, by the element's interpolation): at the cross-sections into thq [nq n_s]
 * and at local coordinate xi of element e into *th_e.  Returns 1, or 0 and writes
 * nothing (rho_inf = 1, whose accelerations ring, or quasi-static): the caller
 * extrapolates on its own. */
int lce_rod_predict_theta(const lce_rod *r, double dt, int e, double xi, double *thq, double *th_e);
/* Copy the current iterate (after the last step) into u. */
void lce_rod_get_unknowns(const lce_rod *r, double *u);
/* Residual res[] of the step equations (dt > 0 and inertia = on: Newmark step from the
 * accepted state; dt <= 0 or inertia = off: equilibrium) at u, and, if jac is not NULL
 * (an lce_band of size lce_rod_n_unknowns with kl = ku = 5), their Jacobian.
 * LCE_OK or LCE_ENAN. */
int lce_rod_eval(lce_rod *r, double dt, const double *eps_bar, const double *kappa_s,
                 const double *u, double *res, lce_band *jac);

/* --- Linearization (the stability analysis) -------------------------------------------
 * The semi-discrete dynamics the dynamic step integrates, in the scaled variables of u
 * and scaled time tau = t / lce_rod_time_scale(r):
 *   M u'' + C u' + R(u; eps_bar, kappa_s) = 0,
 * R the equilibrium residual (lce_rod_eval with dt <= 0; its element rows are
 * algebraic: M = C = 0 there).  Fills, column-major N x N (N = lce_rod_n_unknowns):
 * K = dR/du at u (clamp rows identity, as the assembler leaves them), M the mass of the
 * dynamic step (consistent translational with the tip mass, lumped rotary; zero on
 * clamp rows), C its damping (the viscous force on the translations; Kelvin-Voigt on
 * the moment rows and, through the axial strain rate, on the element rows; zero on
 * clamp rows), and
 * D = dR/d(eps_bar, kappa_s), N x 2 n_cs (n_cs = nq n_s): the eps_bar sections, then the
 * kappa_s sections [per 1/m], zero on clamp rows; cdir[2 n_s] the unit direction of each
 * element's chord at u.  Any of K, M, C, D, cdir may be NULL.  Whatever the inertia
 * setting (M and C are those of inertia = on).  Uses the rod's own band and scratch
 * (a later step refactors).  LCE_OK or LCE_ENAN. */
int lce_rod_linearize(lce_rod *r, const double *eps_bar, const double *kappa_s, const double *u,
                      double *K, double *M, double *C, double *D, double *cdir);
/* sqrt(rho A L^4/(E I)) [s], the rod's time unit; L [m] its length unit. */
double lce_rod_time_scale(const lce_rod *r);

#endif
