/* stability.h -- linear stability of the steady lit equilibrium: the steady state, the
 * coupled system linearized about it, its eigenvalues, and the parameter value where the
 * leading pair crosses into the right half plane (a Hopf point; issue 16).
 * Sits above the stages and split, beside main: it uses the stages and the rod's
 * linearization through their headers; nothing calls it but main and the tests.  It
 * never prints: messages go into the caller's err buffer, results into structs.
 *
 * The system (docs/stability.md has the derivation and the checks).  The semi-discrete
 * equations the time stepper integrates, on the same mesh, sections and layers:
 *   rod        M q'' + c M_t q' + R(q, f; eps_bar, kappa_s)/t_s^2 = 0,  R_f(q, f; eps_bar) = 0
 *              (rod.h lce_rod_linearize: node rows, the element rows algebraic)
 *   photochem  n_c' = Gamma Jl (1 - n_c) - n_c/tau, Beer-Lambert from the lit face with
 *              J_in = lit Jbar |cos(theta_cs + alpha)| (photochem.h lce_photo_column)
 *   heat       rho c_s T' = -K (T - T_env) + bw .* H(n_c, theta_cs)  (heat.h; only when
 *              modeled: effects != chemical)
 *   strains    eps_bar, kappa_s = lce_photo_strain(n_c, T) (linear, eqs. 1, 10, 11)
 * Steady state: every time derivative zero -- exactly the fixed point of lce_split_step
 * (the photochemistry's relax of the steady J, CN's K theta = b(H), the Newmark step at
 * rest is the static equilibrium).  Found by Newton on the section angles theta_cs
 * (the photochemistry, heat and rod solved exactly inside, the Jacobian from their
 * linearizations), from the straight beam, then with continuation in Jbar, then from a
 * time march of the split; the info says which.
 * Linearization x' = A x: the full Jacobian (unknowns q, f, v, n_c, T; clamped dofs
 * removed) is reduced exactly to an ODE before the eigenvalues: each element's force is
 * split along and across its chord; the axial part is algebraic with the compliance
 * 1/EA and is eliminated (Schur complement); the transverse part is the multiplier of
 * the unshearability constraint G q = 0, eliminated with an orthonormal basis Z of
 * null(G) (q = Z y).  What remains, x = (y, y', n_c, T), has a regular mass matrix, so
 * every eigenvalue is finite (no infinite eigenvalues to discard, none of the spurious
 * large ones a pencil of index 3 leaves in floating point); dgeev with balancing for the
 * spectrum, the leading eigenvalues polished by inverse iteration on the reduced pencil
 * (M_r not inverted: docs/stability.md, Eigenvalues).
 *
 * Units: eigenvalues in 1/s (re = growth rate sigma, im = angular frequency); key values
 * in the key's SI unit.
 */
#ifndef LCE_STABILITY_H
#define LCE_STABILITY_H

#include <stddef.h>

#include "params.h"

/* How the steady state was found. */
enum { LCE_STEADY_NEWTON = 1, LCE_STEADY_CONTINUATION = 2, LCE_STEADY_MARCH = 3 };

/* One eigenvalue and what its eigenvector is made of. */
typedef struct {
    double re, im;          /* [1/s]; im >= 0 (of a complex pair only the upper one) */
    int rod_mode;           /* the rod's own mode (at the equilibrium, without light
                             * feedback and damping; 1 = lowest frequency) carrying the
                             * largest mass-weighted share of the rod part; 0: none */
    double share_rod, share_photo, share_heat;
                            /* shares of the eigenvector's strain-equivalent norm: the
                             * bending strain h/2 dkappa, C_ch dn_c, C_th dT, each
                             * integrated over the beam (sum 1) */
} lce_stab_mode;

typedef struct {
    int steady_method;      /* LCE_STEADY_* */
    int steady_iters;       /* Newton iterations on theta_cs (all continuation steps) */
    int steady_substeps;    /* continuation steps in Jbar (1: none) */
    double steady_t_march;  /* time marched before Newton [s] (0: none) */
    double steady_residual; /* max |Phi(theta) - theta| at the end [rad] */
    double tip_x, tip_y, tip_theta;   /* equilibrium tip [m], [rad] */
    double graze;           /* smallest |cos(theta_cs + alpha)| over the lit sections (1 dark) */
    int n_graze_odd;        /* lit sections at grazing, dark, linearized by their odd part
                             * (lce_stab_linearize) */
    int n_full;             /* unknowns of the full linearization */
    int n_reduced;          /* of the reduced ODE (the eigenproblem's size) */
    double rcond_G;         /* rank check of the constraint Jacobian G */
    int n_modes;            /* eigenvalues listed in modes (conjugates dropped) */
} lce_stab_info;

typedef struct lce_stab lce_stab;

/* Whether the analysis applies to the validated parameters p.  LCE_OK, or LCE_EPARSE
 * with one line in err naming the key (where it was set) and why: steady light needs
 * pulse_off = 0 (or no light), decay = on under light (else n_c grows until full
 * bleaching, no lit equilibrium), inertia = on (the quasi-static model has no inertia
 * and no oscillation to find).  The grazing test needs the equilibrium: see
 * lce_stab_linearize. */
int lce_stab_applies(const lce_params *p, char *err, size_t errlen);

/* Everything for p (kept by pointer; must outlive st): mesh, sections, a quasi-static
 * rod on the same element, work space.  NULL on failure with *rc = LCE_ENOMEM or
 * LCE_EARG (p cannot be discretized). */
lce_stab *lce_stab_alloc(const lce_params *p, int *rc);
void lce_stab_free(lce_stab *st);

/* The steady lit equilibrium, Newton from the section angles theta0[n_cs] (NULL:
 * straight), then the fallbacks (file header).  LCE_OK; LCE_EPARSE (err names the key
 * alpha) when Newton fails with its iterates at grazing incidence (|cos(theta + alpha)|
 * < 1e-4 at a lit section: the kink of eq. 14-15, where no linearization applies); or
 * LCE_ENEWTON with err saying why no equilibrium was found. */
int lce_stab_steady(lce_stab *st, const double *theta0, char *err, size_t errlen);

/* The reduced linearization at the steady state.  A lit section within GRAZE (1e-6) of
 * grazing incidence, where J |cos(theta + alpha)| is not differentiable, is linearized
 * by its odd part when its column is dark and mirror-symmetric and the beam carries no
 * internal force (the straight beam along the light: a perturbation dtheta lights one
 * face or the other with J |dtheta|; the odd part of the column's response, which alone
 * bends the beam, is linear in J dtheta, the even part only stretches the straight beam
 * and does not act back: stability_lin.c); info.n_graze_odd counts them.  LCE_OK;
 * LCE_EPARSE (err names the section and the key alpha) at any other grazing section;
 * LCE_ELAPACK when a factorization fails (err says which). */
int lce_stab_linearize(lce_stab *st, char *err, size_t errlen);

/* Eigenvalues of the reduced system (dgeev), sorted by real part (largest first), with
 * the descriptions of the first nvec (eigenvectors: the expensive part; 0 allowed); the
 * first npolish (clusters within 1e-6 relative skipped and not counted) refined by
 * inverse iteration on the reduced pencil (lce_stab_track; dgeev's error on the slow
 * eigenvalues grows to 1e-4 relative past 100 elements, the polished ones' is the full
 * pencil's to 1e-11: docs/stability.md).  LCE_OK or LCE_ELAPACK. */
int lce_stab_eigen(lce_stab *st, int nvec, int npolish);

/* The leading eigenvalue only, by inverse iteration on the reduced pencil (A - s B, M_r
 * not inverted) about the shift (sr, si) [1/s]
 * (e.g. the last one of a path), verified: LCE_OK, or LCE_ENEWTON when the iteration
 * does not settle within tolerance (the caller then takes lce_stab_eigen). */
int lce_stab_track(lce_stab *st, double sr, double si, lce_stab_mode *out);

const lce_stab_info *lce_stab_get_info(const lce_stab *st);
/* The modes after lce_stab_eigen (info->n_modes of them). */
const lce_stab_mode *lce_stab_modes(const lce_stab *st);
/* The rod's own undamped frequencies at the equilibrium [rad/s], ascending, after
 * lce_stab_linearize (*n of them). */
const double *lce_stab_rod_omega(const lce_stab *st, int *n);
/* Section angles of the steady state [rad] (*n_cs of them). */
const double *lce_stab_theta(const lce_stab *st, int *n_cs);

/* ---- the full system (tests) -------------------------------------------------------
 * Unknowns x (n_full): free node dofs q (scaled as the rod's u), element forces f, node
 * velocities v (scaled length per second), n_c [n_cs n_z], T [n_cs n_z, when modeled].
 * B x' = F(x), B = diag(I, 0, M, I, rho c_s I). */
/* x at the steady state. */
void lce_stab_full_state(const lce_stab *st, double *x);
/* F(x).  LCE_OK or LCE_ENAN. */
int lce_stab_full_residual(lce_stab *st, const double *x, double *F);
/* A = dF/dx at the steady state and B, dense n_full x n_full (column-major). */
int lce_stab_full_jacobian(lce_stab *st, double *A, double *B);
/* The eigenvector of the eigenvalue nearest (sr, si) [1/s] (inverse iteration, as
 * lce_stab_track) in the full unknowns: real and imaginary parts xr, xi [n_full] (the
 * force block zero: the time stepper finds the forces itself), its eigenvalue in *md.
 * LCE_OK, LCE_ENEWTON or LCE_ELAPACK. */
int lce_stab_full_vector(lce_stab *st, double sr, double si, double *xr, double *xi,
                         lce_stab_mode *md);
/* The reduced matrix (x' = S x), n_reduced x n_reduced column-major. */
const double *lce_stab_reduced(const lce_stab *st);

/* ---- the critical value of a key ------------------------------------------------- */

#define LCE_STAB_MAXPATH 512
#define LCE_STAB_MAXCROSS 16
#define LCE_STAB_NOTE 1400   /* bytes of a note: the longest reason (a grazing refusal,
                              * ~420 bytes with its key's location and every number at its
                              * widest) with the point's "KEY = value: " before it */

typedef struct {
    char key[64];           /* a real-valued scene key */
    double lo, hi;          /* range, lo < hi */
    int all;                /* every crossing in [lo, hi]; else the first from lo */
    int points;             /* grid samples (>= 3; default 16): log-spaced when
                             * 0 < lo and hi/lo >= 10, else linear */
    double rtol;            /* relative width of the final bracket (default 1e-6) */
} lce_stab_find_opts;

typedef struct {
    double key;             /* value [key's unit] */
    int ok;                 /* 0: the analysis did not apply here (why: in note) */
    lce_stab_mode lead;     /* the leading eigenvalue */
    double tip_x, tip_y;
    int steady_method;
} lce_stab_point;

typedef struct {
    int n_path;             /* every evaluation, sorted by key */
    lce_stab_point path[LCE_STAB_MAXPATH];
    int n_cross;
    double crit[LCE_STAB_MAXCROSS];       /* key values where sigma = 0 */
    double crit_freq[LCE_STAB_MAXCROSS];  /* onset frequency there [Hz] */
    double crit_width[LCE_STAB_MAXCROSS]; /* final bracket width [key's unit] */
    int crit_refined[LCE_STAB_MAXCROSS];  /* 1: to rtol; 0: the bracket only, a point
                                           * inside not analysable (cross_note) */
    int crit_dir[LCE_STAB_MAXCROSS];      /* +1 sigma rises through 0 with key, -1 falls */
    /* lce_stab_find_err only (lce_stab_find: err NAN, n_s the scene's): crit and crit_freq
     * are then Richardson's extrapolation from the fine solve (n_s elements) and the coarse
     * one (n_s_coarse), crit_err, crit_freq_err the fine solve's error it estimates
     * (|fine - coarse|/(r^2 - 1), r = n_s/n_s_coarse: the mesh order 2), which bounds the
     * extrapolated value's; NAN: not estimated (why: cross_note) */
    double crit_err[LCE_STAB_MAXCROSS], crit_freq_err[LCE_STAB_MAXCROSS];
    double crit_fine[LCE_STAB_MAXCROSS], crit_coarse[LCE_STAB_MAXCROSS];
    double freq_fine[LCE_STAB_MAXCROSS], freq_coarse[LCE_STAB_MAXCROSS];
    int crit_n_s[LCE_STAB_MAXCROSS], crit_n_s_coarse[LCE_STAB_MAXCROSS];
    int n_eval, n_full_eig, n_tracked;    /* evaluations, full eigen solves, tracked */
    int n_grid;                           /* grid points sampled */
    int n_skipped;                        /* points (grid or bracket) where the analysis did
                                           * not apply; the path holds them with ok = 0 */
    int n_grid_ok;                        /* grid points analysed */
    char note[LCE_STAB_NOTE];             /* the first reason a point was skipped */
    char cross_note[LCE_STAB_NOTE];       /* the first reason a crossing stayed a bracket */
    int steady_worst;                     /* the most expensive steady method used */
} lce_stab_find_result;

void lce_stab_find_defaults(lce_stab_find_opts *o);
/* Sample sigma(key) = max Re(lambda) on the grid (each point continuing the steady state
 * of the previous one), then refine every sign change (the first only, unless all) by
 * Brent's method on the leading eigenvalue, tracked by inverse iteration from the last
 * one.  A sign change whose bracket holds a value the analysis does not apply to (an
 * equilibrium at grazing incidence, say) is a crossing with crit_refined = 0: crit the
 * better end of the bracket reached, crit_width its width.  p is not changed (copies
 * are).  LCE_OK (n_cross may be 0); LCE_EPARSE for a bad
 * key or range, or a value the scene refuses (err says which); LCE_ENOMEM. */
int lce_stab_find(const lce_params *p, const lce_stab_find_opts *o, lce_stab_find_result *res,
                  char *err, size_t errlen);

/* The skipped points of the path named as runs of neighbours: "KEY = a .. b (n points),
 * KEY = c" into buf (empty when none); never cut silently (ends in "..." if len is short). */
void lce_stab_skipped_ranges(const lce_stab_find_result *res, const char *key, char *buf, size_t len);

/* ---- the discretization from tol, and the error of what is found (issue 21) --------
 * A critical value's relative error target is LCE_STAB_TOL_FACTOR tol (1e-3 at the
 * default tol = 1e-4: tol is a run's tip accuracy in units of L; docs/stability.md,
 * Discretization). */
#define LCE_STAB_TOL_FACTOR 10.0

/* alpha within LCE_STAB_ALPHA_SNAP of pi/2 (mod pi), i.e. pi/2 as rounded to four
 * decimals (1.5708), taken as exactly that: the light along the straight beam, the
 * grazing case the analysis linearizes by its odd part.  Returns 1 (and sets p->alpha)
 * when it moved alpha, else 0. */
#define LCE_STAB_ALPHA_SNAP 5e-5
int lce_stab_snap_alpha(lce_params *p);

/* out = in with the discretization the analysis takes from tol: n_z as a run takes it
 * (lce_split_choose), a uniform mesh (the threshold's error is smallest there), n_s
 * (even) from the measured error model of a critical value K/n_s^2 <= target
 * (stability_tol.c), alpha snapped (lce_stab_snap_alpha).  A key set on the command line
 * is taken as it is; a scene file's n_s and n_z are floors.  *grow: 1 when n_s may be
 * doubled where the Richardson estimate is above target (n_s not set on the command
 * line, tol > 0).  buf: one line saying what was chosen and why.  LCE_OK, LCE_ENOMEM, or
 * LCE_EPARSE (err: the chosen discretization cannot be built). */
int lce_stab_choose(const lce_params *in, lce_params *out, int *grow, char *buf, size_t len);

/* The model's relative error of a critical value on n_s uniform elements. */
double lce_stab_ns_error(int n_s);

/* lce_stab_find with errors (issue 21): the grid and a first refinement on the coarse
 * mesh (n_s/2 elements: the path), then every crossing refined again on p's n_s (Brent
 * from a bracket about the coarse one), Richardson between the two (the result's crit,
 * crit_err...).  grow: while a crossing's estimate is above target (relative) n_s is
 * doubled (at most to 128) and the crossing solved again, the last fine solve the new
 * coarse one.  p's n_s < 4: no estimate (crit_err NAN).  Codes as lce_stab_find. */
int lce_stab_find_err(const lce_params *p, const lce_stab_find_opts *o, int grow, double target,
                      lce_stab_find_result *res, char *err, size_t errlen);

/* The leading eigenvalue md (of p's discretization) tracked on n_s/2 elements: the
 * coarse growth rate and angular frequency, for Richardson (mesh order 2).  LCE_OK;
 * LCE_ENEWTON when the coarse analysis fails or its eigenvalue is not md's branch;
 * LCE_ENOMEM; LCE_EARG when n_s < 4. */
int lce_stab_mode_coarse(const lce_params *p, const lce_stab_mode *md, double *re, double *im);

#endif
