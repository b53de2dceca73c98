/* stability_impl.h -- private state of the stability analysis (src/stability/stability*.c; tests
 * may include it).
 *   stability.c        life cycle, applicability, sections, eigenvalues and modes
 *   stability_steady.c the steady lit equilibrium
 *   stability_lin.c    the full residual and Jacobian, the exact reduction to an ODE
 *   stability_find.c   the critical value of a key (grid, Brent, tracking) */
#ifndef LCE_STABILITY_IMPL_H
#define LCE_STABILITY_IMPL_H

#include "linalg.h"
#include "rod.h"
#include "stability.h"

#define GRAZE 1e-6   /* |cos(theta + alpha)| below this at a lit section: not linearizable */

struct lce_stab {
    const lce_params *p;
    lce_params prod;          /* p with inertia = off: the equilibrium rod (method STATIC) */
    int n_s, n_z, nq, n_cs;   /* elements, layers, sections per element, sections */
    int use_heat;             /* effects != chemical: T is a state */
    int N;                    /* rod unknowns (5 n_s + 3) */
    double t_s;               /* rod time scale [s] */
    double *S;                /* nodes [n_s+1] [m] */
    double *lit;              /* lit fraction per section [n_cs] */
    double xi[2];             /* sections' local coordinates in an element */
    lce_rod *rod;             /* quasi-static, STATIC: the equilibrium and its Jacobian */
    /* heat operator (heat.h) and its factors for steady solves */
    double *hd, *he, *hbw;    /* [n_z] */
    lce_sptri *hK;
    /* strain weights: d eps_bar/d n_j, d kappa_s/d n_j, the same by T_j [n_z each] */
    double *sne, *snk, *ste, *stk;
    /* the steady state */
    double *th, *Js, *nc, *T, *eb, *ks, *u;   /* theta_cs, Jsurf [n_cs]; n_c, T [n_cs n_z];
                                               * eb, ks [n_cs]; rod unknowns [N] */
    signed char *face;        /* lit face per section [n_cs] */
    signed char *odd;         /* 1: a dark section at grazing incidence, linearized by its
                               * odd part (stability_lin.c) [n_cs] */
    int have_steady;
    int steady_from;          /* tests: start lce_stab_steady at this fallback (LCE_STEADY_*;
                               * 0: Newton first) */
    /* rod linearization at the steady state (dense N x N; D N x 2 n_cs; cdir 2 n_s) */
    double *K, *M, *C, *D, *cdir;
    /* photochemistry per section: drate_dn, dH_dn [n_z^2], drate_dJ, dH_dJ [n_z] */
    double *Pn, *Hn, *PJ, *HJ;
    double *dJ;               /* dJsurf/dtheta_cs [n_cs] */
    /* the full system: index maps and sizes */
    int nqf;                  /* free node dofs */
    int *qidx;                /* their u slots [nqf] */
    int nf;                   /* full unknowns */
    int iq, ifr, iv, in, iT;  /* block offsets in x: q, f, v, n_c, T */
    /* the reduced system */
    int my;                   /* dim y = nqf - n_s */
    int m;                    /* reduced size 2 my + n_cs n_z (1 + use_heat) */
    double *Afull, *Bfull;    /* [nf^2] */
    double *Z;                /* [nqf my] */
    double *Mr, *Kr;          /* [my^2] reduced mass and stiffness */
    double *Sred;             /* [m^2] x' = Sred x */
    double *Ap, *Bp;          /* [m^2] the same as the pencil B x' = A x, M_r not inverted
                               * (B = diag(I, M_r, I)), rows and columns equilibrated:
                               * x = pcs .* x_p (stability_lin.c) */
    double *pcs;              /* [m] the pencil's column scales */
    double *omega;            /* [my] rod's own frequencies [rad/s] */
    double *phi;              /* [my^2] their M_r-orthonormal shapes */
    double *work, *work2;     /* [max(nf, m)^2] */
    lce_dense *dn;            /* dense solver workspace, size max(nf, m) */
    /* eigenvalues */
    int n_modes;
    lce_stab_mode *modes;     /* [m] */
    lce_stab_info info;
};

/* stability_steady.c: the sections' light, n_c, H, T, strains for angles th (into the
 * state arrays of st; dn_dth etc. not touched).  LCE_OK or a failure code. */
int stab_fields(lce_stab *st, const double *th);
/* stability_lin.c */
int stab_assemble_full(lce_stab *st);
int stab_reduce(lce_stab *st, char *err, size_t errlen);
/* stability.c: description of the reduced eigenvector x (complex, m pairs) of lambda */
void stab_describe(const lce_stab *st, const double *x, double re, double im, lce_stab_mode *md);

#endif
