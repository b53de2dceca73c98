/* rod_impl.h -- private to the rod (src/rod/rod*.c; tests may include it): the state behind
 * lce_rod.priv, the element chord, small inline helpers and the functions the rod's files
 * share.  Not a contract for other modules: they use rod.h.
 *
 * The rod's files (docs/architecture.md draws them):
 *   rod.c         life cycle, method table, public step/accept/reject, output (publish)
 *   rod_elem.c    element geometry: sinc and 1/sinc with derivatives, the chord c_e,
 *                 the divided difference of d/sin(d), the axial strain measure, the
 *                 linear element's interpolation between the nodes
 *   rod_static.c  equilibrium equations (residual, Jacobian), the boundary rows of
 *                 Table 1 shared by every assembler, quasi-static Newton with load steps
 *   rod_ec.c      energy-conserving Newmark / generalized-alpha step: its assembler,
 *                 start-of-step data, the solve
 *   rod_ga.c      the time integrator's coefficients (generalized-alpha from rho_inf),
 *                 the consistent initial acceleration, the kinematics after a step
 *                 (velocities, accelerations, strain rates) and its dissipation
 *   rod_newton.c  Newton with LU reuse and line search, the predictor of its start
 *   rod_cf.c      closed forms of the quasi-static clamped-free rod (2nd and 4th order),
 *                 the order-4 element's interpolation
 *   rod_lin.c     the linearization for the stability analysis: static Jacobian, mass
 *                 and damping of the dynamic step, derivatives by the section inputs
 * Each of rod_cf.c, rod_static.c, rod_ec.c ends with its method-table entries.
 *
 * Scaled variables throughout (rod.c): lengths by L, forces by EI/L^2, moments and
 * energies by EI/L, time by t_scale = sqrt(rho A L^4/EI).  Unknown slots: node i at
 * 5i (x), 5i+1 (y), 5i+2 (theta); element e at 5e+3, 5e+4 (force). */
#ifndef LCE_ROD_IMPL_H
#define LCE_ROD_IMPL_H

#include <math.h>

#include "rod.h"

#define KB 5              /* kl = ku of the Jacobian band */
#define PRE 8             /* start-of-step numbers per element (rod_prep_step) */
#ifndef MASS_MIX
#define MASS_MIX 1.0      /* share of consistent translational mass (1: consistent) */
#endif

/* For the per-element phases of an assembler, called once per element and evaluation
 * (rod_ec.c): inlined, as in the one function they were cut from. */
#if defined(__GNUC__)
#define ROD_INLINE static inline __attribute__((always_inline))
#else
#define ROD_INLINE static inline
#endif

struct rod_method;

/* Coefficients of the time integrator (rod_ga.c): generalized-alpha of Chung and Hulbert
 * with Newmark kinematics, on the energy-conserving element (rod_ec.c).  rho = 1 is the
 * energy-conserving average-acceleration step (am = af = 1/2, beta = 1/4, gamma = 1/2),
 * where every coefficient below takes a value that leaves the old expressions' rounding
 * unchanged (1, 0, 2, or 1/2). */
typedef struct {
    double rho, am, af, beta, gamma;
    double cM, ca;     /* inertia M a_{n+1-am} = M [cM (dq - dt v_n)/dt^2 + ca a_n] */
    double cv;         /* velocity v_{n+1-af} = (cv dq + dkv)/dt, dkv = dt (kvv v_n + dt kva a_n) */
    double kvv, kva;
    double cf, rf;     /* forces at n+1-af: cf (X_{n+1} + rf X_n) */
    double cg;         /* 1/2 - af: geometry at n+1-af, DD + cg (grad D(q_{n+1}) - grad D(q_n)) */
    double cN, cN0;    /* elastic axial force at n+1: N_{n+1} = cN N_af - cN0 N_n */
    double vq, vv, va; /* v_{n+1} = vq dq/dt + vv v_n + dt va a_n */
    double aq, aa;     /* a_{n+1} = aq (dq - dt v_n)/dt^2 + aa a_n */
    double err;        /* beta - 1/6 + (am - af)/2: local position error ~ err dt^2 |a_{n+1} - a_n| */
    int uses_a;        /* the step needs a_n (rho < 1): an initial acceleration */

} rod_ga;

typedef struct rod_priv {
    int n, N;
    int clamp_end;        /* clamped-clamped */
    int dyn;              /* inertia on */
    double L, t_scale;    /* scales: length [m], time sqrt(rho A L^4/EI) [s], */
    double Fs, Es;        /* force EI/L^2 [N], energy EI/L [J] */
    double a;             /* EA/(EI/L^2) = 12 L^2/h^2 */
    double g, c;          /* scaled gravity g t_scale^2/L and damping c t_scale */
    double zeta;          /* scaled Kelvin-Voigt time eta/(E t_scale) */
    double Fx, Fy;        /* scaled dead tip load F/(EI/L^2) (0 for clamped-clamped) */
    double lf, lf_acc;    /* dead-load factor in force (1) / the accepted state is in
                           * equilibrium with (quasi-static: 0 until the first step) */
    rod_ga ga;            /* time integrator (set with the method) */
    double *ds;           /* [n] scaled element lengths */
    double *m, *Jr;       /* [n+1] scaled lumped masses (m[n] includes the tip mass) */
    double *u, *u_acc;    /* [N] current iterate and accepted state */
    double *v, *acc;      /* [3(n+1)] nodal velocity / acceleration at n+1 (scaled) */
    double *v_acc, *a_acc;/* [3(n+1)] accepted */
    double *an, *an_acc;  /* [3(n+1)] Newmark acceleration state a_{n+1} (generalized-alpha) */
    double *an_prev;      /* [3(n+1)] a_{n-1}: the one before an_acc (the predictor) */
    double *offa, *dkv;   /* [3(n+1)] step constants: ca a_n and dkv (rod_ga, rod_prep_step) */
    double *ed, *edd, *ed_acc, *edd_acc; /* [n] axial strain rate and its Newmark acceleration */
    double *Np, *Mp, *Np_acc, *Mp_acc;   /* [n] elastic N, M (scaled) of the published state */
    double kvs, kvi;      /* step constants of the axial Kelvin-Voigt row: 1 + zeta', 1/that */
    double kbc;           /* step constant: d(moment)/d(kappa_{n+1}) = cf + zeta cv/dt */
    double dWl, dWd;      /* ledger increments of the last call (scaled energies) */
    double W_light, W_diss, E0; /* accepted ledger and the energy at t = 0 (scaled) */
    double *R, *du, *ut;  /* [N] scratch */
    double *eb_acc, *ks_acc, *eb_cur, *ks_cur, *eb_sub, *ks_sub; /* [n] element means */
    double *ebq, *ksq;    /* [nq n] section inputs of the current call (nq, xi: lce_rod) */
    double *ebq_acc, *ksq_acc; /* [nq n] those of the accepted step (restored on reject:
                                * the order-4 element interpolates with them) */
    double *thq, *thq_acc;/* [nq n] angle at the sections: current, accepted */
    double dt_cur;        /* scaled dt of the last call */
    lce_band *J;
    double *N_cur, *Q_cur, *N_acc, *Q_acc; /* [n] dynamic: axial force at n+1, shear */
    double *uh1, *uh2;    /* [N] accepted iterates one and two steps back */
    double hh1, hh2;      /* their scaled step sizes (0: not available) */
    int r_at_u;           /* R and rn_u hold the residual at u for the coming solve */
    double rn_u;
    double *pre;          /* [PRE n] dynamic: start-of-step element data (rod_prep_step) */
    int need_init;        /* dynamic: N_0 not yet computed from the first inputs */
    int started;          /* lce_rod_step was called (lce_rod_set_shape refused) */
    int lu_ok;            /* J holds LU factors usable for (lu_dyn, lu_dt) */
    int lu_dyn;
    double lu_dt;
    int j_at_u;           /* J holds the (unfactored) Jacobian at u */
    int lu_old;           /* dynamic: the LU dates from an earlier step (rod_newton) */
    int lu_skip;          /* dynamic: steps left that start with a fresh LU because
                           * the last reuse across steps failed (REUSE_SKIP) */
    const struct rod_method *meth;
    int fresh;            /* next call starts a new step (predictor) */
    int bad;              /* last call failed: restart from the accepted state */
} rod_priv;

/* A step method: one entry of the method table (rod.c), defined in the file of its
 * solver.  Everything that differs between methods is here; nothing else tests which
 * method is in force.
 *   solve    P->u at the end of the step from the accepted state (scaled dt dts, element
 *            means eb, ks of the section inputs in P->ebq, P->ksq); *iters counts linear
 *            solves; LCE_OK or a failure code
 *   theta    the element's own angle at local coordinate xi of element e in state u
 *            (the cross-sections' angles and the probe's come from it)
 *   shape    position and angle inside element e from the published state (lce_rod_shape_at) */
typedef int (*rod_solve_fn)(lce_rod *r, rod_priv *P, double dts, const double *eb,
                            const double *ks, int *iters);
typedef double (*rod_theta_fn)(const lce_rod *r, const double *u, int e, double xi);
typedef void (*rod_shape_fn)(const lce_rod *r, int e, double xi, double *x, double *y, double *th);
typedef struct rod_method {
    const char *name;
    rod_solve_fn solve;
    rod_theta_fn theta;
    rod_shape_fn shape;
    int order_S;       /* order of accuracy along S: 2 (linear-theta element) or 4 */
    int dyn;           /* uses inertia (Newmark): only for inertia = on, and only it */
    int newton;        /* iterative: Newton's start is predicted (rod_predict) */
    int needs_f0;      /* valid only where f = 0 by statics: clamped-free, no gravity */
    int needs_nq;      /* cross-sections per element it needs (0: any) */
    double rho;        /* time integrator's rho_inf (rod_ga): 1, or -1 = the scene's, and
                        * then it fits only where rho_inf < 1 */
} rod_method;

/* The methods (rod_cf.c, rod_static.c, rod_ec.c). */
extern const rod_method rod_method_exact_cf, rod_method_exact_cf4, rod_method_static,
    rod_method_newmark, rod_method_galpha;

/* ---- element geometry (rod_elem.c) ----------------------------------------------------- */

/* Chord c = sinc(d) t(tm) of an element with end angles ta, tb (tm = (ta + tb)/2,
 * d = (tb - ta)/2): the exact mean of t(theta) over the linear-theta element. */
typedef struct {
    double c[2];            /* c = sinc(d) t(tm) */
    double ca[2], cb[2];    /* dc/dtheta_a, dc/dtheta_b */
    double caa[2], cbb[2], cab[2];
} chord;

/* The off-diagonal coefficient of element e's consistent linear-element mass, per unit
 * rho A: MASS_MIX dS/6 of [[2, 1], [1, 2]] (the time steps and the linearization share it). */
static inline double rod_mass_off(const rod_priv *P, int e) { return MASS_MIX * P->ds[e] / 6.0; }
static inline double dot2(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1]; }
static inline void rot90(const double *a, double *b) { b[0] = -a[1]; b[1] = a[0]; }

/* sin(d)/d by its series, for d^2 < 1e-2 (truncation < 1e-17). */
static inline double rod_sinc_series(double d)
{
    const double q = d * d;
    return 1 + q * (-1.0 / 6 + q * (1.0 / 120 + q * (-1.0 / 5040 + q * (1.0 / 362880))));
}

/* sin(d)/d for any d (the series where sin(d)/d would lose digits). */
static inline double rod_sinc(double d) { return d * d < 1e-2 ? rod_sinc_series(d) : sin(d) / d; }

void rod_sinc3(double d, double *s, double *s1, double *s2);
void rod_hinv(double d, double *h, double *h1, double *h2);
void rod_hdiv(double d0, double d1, double *H, double *H1);
void rod_chord(double ta, double tb, chord *k);
double rod_axial_strain(const rod_priv *P, const double *u, int e);
/* The linear-theta element's interpolation (rod_method.theta, .shape). */
double rod_theta_linear(const lce_rod *r, const double *u, int e, double xi);
void rod_shape_linear(const lce_rod *r, int e, double xi, double *x, double *y, double *th);

/* ---- equations and solvers ------------------------------------------------------------- */

/* rod_static.c */
void rod_tip_rows(const rod_priv *P, double *R);
int rod_finish_rows(rod_priv *P, const double *u, double *R, lce_band *J, double fmax,
                    double mmax, double *rn);
int rod_assemble(rod_priv *P, const double *u, const double *eb, const double *ks,
                 double *R, lce_band *J, double *rn);

/* rod_ec.c */
void rod_prep_step(rod_priv *P, double dt);
int rod_assemble_ec(rod_priv *P, const double *u, double dt, const double *eb,
                    const double *ks, double *R, lce_band *J, double *rn);
void rod_finish_dynamic(rod_priv *P, double dt, const double *eb);

/* rod_ga.c */
void rod_ga_set(rod_ga *g, double rho);
int rod_init_accel(rod_priv *P, const double *eb, const double *ks, double dt);
void rod_ga_start(rod_priv *P, double dt);
int rod_ga_predict_angles(const rod_priv *P, double dt, double *up);
void rod_kinematics(rod_priv *P, double dt, const double *lam);

/* rod.c: element means of the section inputs (the midpoint value, or the 2-point Gauss
 * mean), what the linear-theta element takes */
void rod_element_means(const lce_rod *r, const double *ebq, const double *ksq, double *eb,
                       double *ks);

/* rod_newton.c */
int rod_evaluate(rod_priv *P, const double *u, int dyn, double dt, const double *eb,
                 const double *ks, double *R, lce_band *J, double *rn);
int rod_newton(lce_rod *r, rod_priv *P, int dyn, double dt, const double *eb, const double *ks,
               int *iters);
void rod_predict(rod_priv *P, int dyn, double dts, const double *eb, const double *ks);


#endif
