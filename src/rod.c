/* rod.c -- planar extensible, unshearable Kirchhoff rod, eqs. (6)-(11) with the
 * boundary conditions of Table 1: mixed finite elements from a discrete Lagrangian,
 * Newton with an analytic Jacobian in LAPACK band storage, quasi-static or Newmark.
 *
 * Continuum (paper): r' = lambda t(theta), t = (cos theta, sin theta)      (6)
 *   kappa = theta'                                                          (7)
 *   f' = rho A r'' (+ gravity -rho A g e2, + damping -c rho A r')          (8)
 *   M' + lambda (t x f).e3 = rho I theta''                                  (9)
 *   N = f.t = EA (eps - eps_bar),  M = EI (kappa - kappa_s)                 (10), (11)
 * with A = w h, I = w h^3/12, lambda = 1 + eps.
 *
 * Discretization.  Nodes i = 0..n (reference S_i, any spacing), elements e = [i, i+1]
 * of length dS_e.  Unknowns: r_i = (x_i, y_i), theta_i per node, f_e = (fx_e, fy_e)
 * per element.  theta is linear on an element, so kappa_e = (theta_{e+1} - theta_e)/dS_e
 * (eq. 7) and the exact mean of t over the element is the chord vector
 *   c_e = sinc(d) (cos tm, sin tm),  tm = (theta_e + theta_{e+1})/2,
 *                                    d = (theta_{e+1} - theta_e)/2.
 * Eq. (6) integrated over the element with constant stretch:
 *   g_e = r_{e+1} - r_e - lambda_e dS_e c_e = 0,
 *   lambda_e = 1 + eps_bar_e + (f_e . c_e)/EA           (eq. 10 with N_e = f_e . c_e)
 * i.e. the stationarity conditions of the Hellinger-Reissner functional
 *   Pi*(r, theta, f) = sum_e dS_e EI/2 (kappa_e - kappa_s_e)^2
 *        + f_e . (r_{e+1} - r_e - (1 + eps_bar_e) dS_e c_e) - dS_e (f_e . c_e)^2/(2 EA)
 *        + sum_i m_i g y_i.
 * Its value at a solution is the elastic + gravity energy: E_el = sum_e dS_e [EA/2
 * (eps_e - eps_bar_e)^2 + EI/2 (kappa_e - kappa_s_e)^2], zero in the spontaneous state.
 * Equations (masses m_i = rho A l_i, J_i = rho I l_i, l_i tributary length; the
 * dynamic step uses the consistent translational mass, see below):
 *   node translation (8):  m_i r''_i + c m_i r'_i + m_i g e2 + f_{i-1} - f_i = 0
 *   node rotation    (9):  J_i theta''_i + M_{i-1} - M_i
 *                           - sum_{e ni i} lambda_e dS_e f_e . dc_e/dtheta_i = 0
 *   element          (6):  g_e = 0,
 * M_e = EI (kappa_e - kappa_s_e) (11).  The static Jacobian is the (symmetric,
 * indefinite) Hessian of Pi*.  Clamped dofs (Table 1: r(0) = 0, theta(0) = 0, and for
 * clamped-clamped theta(L) = 0, r(L) = (L, 0)) have their equation replaced by an
 * identity row; the free end (f(L) = 0, M(L) = 0) is natural: f_n and M_n do not exist.
 * Damping (key `damping` = c [1/s]) is a viscous force -c rho A v per length on the
 * translations only (no rotary damping); it removes energy at rate c sum m_i |v_i|^2.
 *
 * Exactness: with f = 0 (clamped-free, no gravity, quasi-static) the equations give
 * kappa_e = kappa_s_e and r_{e+1} - r_e = (1 + eps_bar_e) dS_e c_e, the exact integral of
 * (6) for piecewise-constant curvature: a uniform kappa_s gives the exact circular arc
 * scaled by 1 + eps_bar, on any mesh, to round-off.
 *
 * Unknown ordering x0 y0 th0 fx0 fy0 x1 y1 th1 fx1 fy1 ... x_n y_n th_n (N = 5n + 3),
 * equations in the same slots (node rows, then the element's two constraint rows):
 * the rotation row of node i reaches th_{i-1} (offset -5) and th_{i+1} (offset +5), so
 * the Jacobian is banded with kl = ku = 5.  Scaling: lengths by L, forces by EI/L^2,
 * moments and energies by EI/L, time by T0 = sqrt(rho A L^4/EI); the only large number
 * left is EA/(EI/L^2) = 12 L^2/h^2, which enters only as its inverse (compliance), so
 * every Jacobian entry is O(1/dS) or smaller and dgbtrf's partial pivoting is safe.
 *
 * Time stepping (inertia = on): Newmark average acceleration (beta = 1/4, gamma = 1/2)
 * kinematics, q_{n+1} = q_n + dt/2 (v_n + v_{n+1}), with the momentum balance averaged
 * over the step and the internal forces taken as a discrete gradient (energy-momentum
 * variant, see assemble_ec): plain Newmark with the constraint forces at t_{n+1} was
 * measured to lose 4e-3 of the energy in 100 periods at small amplitude and to blow up
 * (+22 % in 20 steps, then Newton failure) on the 1 rad release.  The variant satisfies
 *   E_kin + E_el + E_grav at n+1 = same at n - dt c sum m |v_mid|^2   (fixed inputs)
 * exactly (to the Newton tolerance): node rows times (q_{n+1} - q_n) give the change of
 * kinetic energy; the bending energy is quadratic and gravity linear, so their midpoint
 * gradients are exact discrete gradients; the axial/shear part uses D(q_{n+1}) - D(q_n)
 * = DD . (q_{n+1} - q_n) for the strain measures D1 (axial), D2 (shear) with the axial
 * force at the mean, Nm = (N_n + N_{n+1})/2, and D2 = 0 at both ends of the step.
 * Translational mass: consistent linear-element mass (MASS_MIX = 1; measured frequency
 * error on the graded mesh 7.8e-4 lumped vs -5.8e-5 consistent), rotary inertia J_i
 * lumped.  The scheme needs q_0, v_0 = 0 and N_0 = EA (eps - eps_bar) of the initial
 * shape only (no initial acceleration); reported accelerations are the step means
 * (v_{n+1} - v_n)/dt and f at t_{n+1} is (N_{n+1} c + Q c_perp)/|c|^2.
 * Quasi-static (inertia = off): the equations above without inertia and damping.
 *
 * Methods (a table, chosen once at alloc, rod.h): quasi-static clamped-free without
 * gravity is solved in closed form (f = 0, see Exactness above; no Newton, no LU);
 * otherwise Newton.  Newton: start from the last iterate (first call of a step: the
 * accepted state, or q_n + dt v_n when dynamic, replaced by the extrapolation of the
 * last accepted iterates when that has the smaller residual, see predict()),
 * backtracking line search on the scaled residual norm, stop when the scaled update is
 * <= 1e-10 (quadratic convergence then leaves ~1e-20) or the residual
 * is at round-off.  Modified Newton: the band LU is kept across iterations, split
 * calls and steps (same mode and dt) while the full step it gives contracts by
 * <= RHO_REUSE; else the Jacobian is refactored at the current iterate (r->true_newton
 * forces a refactor at every iterate).  Quasi-static failures are retried with 2, 4,
 * ... 64 load increments of (eps_bar, kappa_s) from the accepted state.
 */
#include "rod.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lce_error.h"

#define KB 5              /* kl = ku */
#define MAXIT 40          /* Newton iterations per solve */
#define MAXLS 12          /* line-search halvings */
#define TOL_DU 1e-10      /* scaled update */
#define TOL_R 1e-14       /* scaled residual: already at round-off */
#define MAXSUB 64         /* load increments (quasi-static) */
#ifndef RHO_REUSE
#define RHO_REUSE 0.03    /* modified Newton: refactor above this contraction ratio
                           * (measured best of 0.03/0.1/0.2 on slowly varying inputs) */
#endif
#define PRE 6             /* start-of-step numbers per element (prep_step) */
#ifndef MASS_MIX
#define MASS_MIX 1.0      /* share of consistent translational mass (1: consistent) */
#endif

typedef struct rod_priv {
    int n, N;
    int clamp_end;        /* clamped-clamped */
    int dyn;              /* inertia on */
    double L, T0, Fs, Es; /* scales: [m], [s], force EI/L^2 [N], energy EI/L [J] */
    double a;             /* EA/(EI/L^2) = 12 L^2/h^2 */
    double g, c;          /* scaled gravity g T0^2/L and damping c T0 */
    double *ds;           /* [n] scaled element lengths */
    double *m, *Jr;       /* [n+1] scaled lumped masses */
    double *u, *u_acc;    /* [N] current iterate and accepted state */
    double *v, *acc;      /* [3(n+1)] nodal velocity / acceleration at n+1 (scaled) */
    double *v_acc, *a_acc;/* [3(n+1)] accepted */
    double *R, *du, *ut;  /* [N] scratch */
    double *eb_acc, *ks_acc, *eb_cur, *ks_cur, *eb_sub, *ks_sub; /* [n] element means */
    double *ebq, *ksq;    /* [nq n] section inputs of the current call (nq, xi: lce_rod) */
    double *thq, *thq_acc;/* [nq n] angle at the sections: current, accepted */
    int hi;               /* closed form of 4th order along S (EXACT_CF with nq = 2) */
    double dt_cur;        /* scaled dt of the last call */
    lce_band *J;
    double *N_cur, *Q_cur, *N_acc, *Q_acc; /* [n] dynamic: axial force at n+1, shear */
    double *uh1, *uh2;    /* [N] accepted iterates one and two steps back */
    double hh1, hh2;      /* their scaled step sizes (0: not available) */
    int r_at_u;           /* R and rn_u hold the residual at u for the coming solve */
    double rn_u;
    double *pre;          /* [PRE n] dynamic: start-of-step element data (prep_step) */
    int need_init;        /* dynamic: N_0 not yet computed from the first inputs */
    int lu_ok;            /* J holds LU factors usable for (lu_dyn, lu_dt) */
    int lu_dyn;
    double lu_dt;
    int j_at_u;           /* J holds the (unfactored) Jacobian at u */
    const struct rod_method *meth;
    int fresh;            /* next call starts a new step (predictor) */
    int bad;              /* last call failed: restart from the accepted state */
} rod_priv;

/* ---- element geometry: chord c_e and its theta-derivatives -------------------------- */

typedef struct {
    double c[2];            /* c = sinc(d) t(tm) */
    double ca[2], cb[2];    /* dc/dtheta_a, dc/dtheta_b */
    double caa[2], cbb[2], cab[2];
} chord;

/* s = sin(d)/d and its first two derivatives; series below 0.1 (truncation < 1e-17). */
static void sinc3(double d, double *s, double *s1, double *s2)
{
    if (fabs(d) < 0.1) {
        double q = d * d;
        *s = 1 + q * (-1.0 / 6 + q * (1.0 / 120 + q * (-1.0 / 5040 + q * (1.0 / 362880))));
        *s1 = d * (-1.0 / 3 + q * (1.0 / 30 + q * (-1.0 / 840 + q * (1.0 / 45360
                                                   - q * (1.0 / 3991680)))));
        *s2 = -1.0 / 3 + q * (1.0 / 10 + q * (-1.0 / 168 + q * (1.0 / 6480 - q * (1.0 / 443520))));
    } else {
        double sn = sin(d), cs = cos(d);
        *s = sn / d;
        *s1 = (d * cs - sn) / (d * d);
        *s2 = -*s - 2 * *s1 / d;
    }
}

/* sin(d)/d for d^2 < 1e-2 (truncation < 1e-17). */
static inline double sinc_small(double d)
{
    double q = d * d;
    return 1 + q * (-1.0 / 6 + q * (1.0 / 120 + q * (-1.0 / 5040 + q * (1.0 / 362880))));
}

static void chord_eval(double ta, double tb, chord *k)
{
    double tm = 0.5 * (ta + tb), d = 0.5 * (tb - ta), s, s1, s2;
    sinc3(d, &s, &s1, &s2);
    double T[2] = {cos(tm), sin(tm)}, Nn[2] = {-T[1], T[0]};
    for (int j = 0; j < 2; j++) {
        k->c[j] = s * T[j];
        k->ca[j] = 0.5 * (s * Nn[j] - s1 * T[j]);
        k->cb[j] = 0.5 * (s * Nn[j] + s1 * T[j]);
        k->caa[j] = 0.25 * (s2 - s) * T[j] - 0.5 * s1 * Nn[j];
        k->cbb[j] = 0.25 * (s2 - s) * T[j] + 0.5 * s1 * Nn[j];
        k->cab[j] = -0.25 * (s + s2) * T[j];
    }
}

static inline double dot2(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1]; }

/* ---- residual and Jacobian ---------------------------------------------------------- */

static void clamp_row(rod_priv *P, lce_band *J, int row, double *R, double val)
{
    R[row] = val;
    if (!J) return;
    int j0 = row - KB < 0 ? 0 : row - KB, j1 = row + KB > P->N - 1 ? P->N - 1 : row + KB;
    for (int j = j0; j <= j1; j++) *lce_band_ref(J, row, j) = 0.0;
    *lce_band_ref(J, row, row) = 1.0;
}

/* Scaled residual norm: RMS over the rows, translation rows divided by the force
 * magnitude, rotation rows by force + moment magnitudes, constraint rows as they are. */
static double res_norm(const rod_priv *P, const double *R, double fmax, double mmax)
{
    const double w[5] = {1.0 / (1.0 + fmax), 1.0 / (1.0 + fmax), 1.0 / (1.0 + fmax + mmax), 1.0, 1.0};
    double s = 0.0;
    for (int i = 0, d = 0; i < P->N; i++, d = d == 4 ? 0 : d + 1) {   /* d = i % 5 */
        const double v = R[i] * w[d];
        s += v * v;
    }
    return sqrt(s / P->N);
}


/* Table 1: the clamp rows at S = 0 (and at S = L for clamped-clamped) replace their
 * equations by identity rows; then the scaled residual norm.  Shared by both assemblers. */
static int finish_rows(rod_priv *P, const double *u, double *R, lce_band *J, double fmax,
                       double mmax, double *rn)
{
    for (int d = 0; d < 3; d++) clamp_row(P, J, d, R, u[d]);
    if (P->clamp_end) {
        const int b = 5 * P->n;
        clamp_row(P, J, b, R, u[b] - 1.0);
        clamp_row(P, J, b + 1, R, u[b + 1]);
        clamp_row(P, J, b + 2, R, u[b + 2]);
    }
    *rn = res_norm(P, R, fmax, mmax);
    return *rn <= 1e300 ? LCE_OK : LCE_ENAN;
}

/* Residual R (and Jacobian J if not NULL) of the equilibrium equations at u (scaled).
 * Returns the scaled max-norm of R in *rn (translation and rotation rows divided by
 * their force / moment magnitudes), LCE_OK or LCE_ENAN. */
static int assemble(rod_priv *P, const double *u, const double *eb, const double *ks,
                    double *R, lce_band *J, double *rn)
{
    const int n = P->n;
    const double ia = 1.0 / P->a, L = P->L;
    double fmax = 0.0, mmax = 0.0;
    if (J) lce_band_zero(J);
    memset(R, 0, (size_t)P->N * sizeof *R);
    for (int i = 0; i <= n; i++) R[5 * i + 1] += P->m[i] * P->g;   /* gravity */
    for (int e = 0; e < n; e++) {
        const int ia_ = 5 * e, ib = 5 * e + 5;   /* node slots */
        const int ta = ia_ + 2, tb = ib + 2, fr = ia_ + 3;
        const double ds = P->ds[e];
        const double f[2] = {u[fr], u[fr + 1]};
        chord k;
        chord_eval(u[ta], u[tb], &k);
        const double fc = dot2(f, k.c), fca = dot2(f, k.ca), fcb = dot2(f, k.cb);
        const double lam = 1.0 + eb[e] + fc * ia;
        const double Mt = (u[tb] - u[ta]) / ds - ks[e] * L;   /* M_e / (EI/L), eq. (11) */
        if (fabs(f[0]) > fmax) fmax = fabs(f[0]);
        if (fabs(f[1]) > fmax) fmax = fabs(f[1]);
        if (fabs(Mt) + fabs(u[tb] - u[ta]) / ds > mmax) mmax = fabs(Mt) + fabs(u[tb] - u[ta]) / ds;
        /* translation rows (8): f_{i-1} - f_i */
        for (int d = 0; d < 2; d++) {
            R[ia_ + d] -= f[d];
            R[ib + d] += f[d];
        }
        /* rotation rows (9) */
        R[ta] += -Mt - ds * lam * fca;
        R[tb] += Mt - ds * lam * fcb;
        /* constraint rows (6) */
        for (int d = 0; d < 2; d++) R[fr + d] = u[ib + d] - u[ia_ + d] - lam * ds * k.c[d];
        if (!J) continue;
        for (int d = 0; d < 2; d++) {
            lce_band_add(J, ia_ + d, fr + d, -1.0);
            lce_band_add(J, ib + d, fr + d, 1.0);
            lce_band_add(J, fr + d, ia_ + d, -1.0);
            lce_band_add(J, fr + d, ib + d, 1.0);
        }
        const double kb = 1.0 / ds;
        lce_band_add(J, ta, ta, kb - ds * (lam * dot2(f, k.caa) + fca * fca * ia));
        lce_band_add(J, tb, tb, kb - ds * (lam * dot2(f, k.cbb) + fcb * fcb * ia));
        double x = -kb - ds * (lam * dot2(f, k.cab) + fca * fcb * ia);
        lce_band_add(J, ta, tb, x);
        lce_band_add(J, tb, ta, x);
        for (int d = 0; d < 2; d++) {
            double xa = -ds * (lam * k.ca[d] + fca * k.c[d] * ia);
            double xb = -ds * (lam * k.cb[d] + fcb * k.c[d] * ia);
            lce_band_add(J, ta, fr + d, xa);
            lce_band_add(J, fr + d, ta, xa);
            lce_band_add(J, tb, fr + d, xb);
            lce_band_add(J, fr + d, tb, xb);
            for (int d2 = 0; d2 < 2; d2++)
                lce_band_add(J, fr + d, fr + d2, -ds * k.c[d] * k.c[d2] * ia);
        }
    }
    return finish_rows(P, u, R, J, fmax, mmax, rn);
}

/* ---- energy-conserving Newmark step (inertia = on) ----------------------------------- */

/* h = 1/sinc and its first two derivatives. */
static void hinv(double d, double *h, double *h1, double *h2)
{
    double s, s1, s2;
    sinc3(d, &s, &s1, &s2);
    *h = 1.0 / s;
    *h1 = -s1 / (s * s);
    *h2 = -s2 / (s * s) + 2.0 * s1 * s1 / (s * s * s);
}

/* Divided difference H = (h(d1) - h(d0))/(d1 - d0) = int_0^1 h'(d0 + tau (d1 - d0)) dtau
 * of h(d) = d/sin(d), and, if H1 != NULL, dH/dd1.  For |d0|, |d1| < 0.3 (the usual case)
 * from the series h = sum_k HC[k] x^k, x = d^2, exact in the limit d0 -> d1:
 *   H = (d0 + d1) sum_k HC[k] G_k,  G_k = (x1^k - x0^k)/(x1 - x0)
 * with G_0 = 0, G_1 = 1, G_k = (x0 + x1) G_(k-1) - x0 x1 G_(k-2) (no cancellation);
 * else by 4-point Gauss on h' (error ~ |d1 - d0|^8). */
static void hdiv(double d0, double d1, double *H, double *H1)
{
    static const double HC[10] = {0.0, 1.0 / 6, 7.0 / 360, 31.0 / 15120, 127.0 / 604800,
                                  2.13360456416011963e-05, 2.16334744277865964e-06,
                                  2.19232713445676397e-07, 2.22139308539204141e-08,
                                  2.25076747955678672e-09};
    const double x0 = d0 * d0, x1 = d1 * d1;
    if (x0 < 0.09 && x1 < 0.09) {
        /* truncation sum_{k>K} HC[k] 2k |d|^(2k-1): < 6e-19 (K = 9, |d| < 0.3),
         * < 4e-19 (K = 6, |d| < 0.1) */
        const int K = (x0 < 0.01 && x1 < 0.01) ? 6 : 9;
        const double sa = x0 + x1, pb = x0 * x1;
        double g2 = 0.0, g1 = 1.0, q2 = 0.0, q1 = 0.0, a = HC[1], b = 0.0;
        for (int k = 2; k <= K; k++) {   /* g = G_k, q = dG_k/dx1 (only for H1) */
            const double g = sa * g1 - pb * g2;
            a += HC[k] * g;
            if (H1) {
                const double q = g1 + sa * q1 - x0 * g2 - pb * q2;
                b += HC[k] * q;
                q2 = q1;
                q1 = q;
            }
            g2 = g1;
            g1 = g;
        }
        *H = (d0 + d1) * a;
        if (H1) *H1 = a + 2.0 * d1 * (d0 + d1) * b;
        return;
    }
    static const double X[4] = {0.0694318442029737, 0.3300094782075719,
                                0.6699905217924281, 0.9305681557970263};
    static const double W[4] = {0.1739274225687269, 0.3260725774312731,
                                0.3260725774312731, 0.1739274225687269};
    double a = 0.0, b = 0.0;
    for (int k = 0; k < 4; k++) {
        double h, h1, h2;
        hinv(d0 + X[k] * (d1 - d0), &h, &h1, &h2);
        a += W[k] * h1;
        b += W[k] * X[k] * h2;
    }
    *H = a;
    if (H1) *H1 = b;
}

static inline void rot90(const double *a, double *b) { b[0] = -a[1]; b[1] = a[0]; }

/* Residual and Jacobian of one energy-conserving Newmark step (see the file header):
 *   (2/dt^2) m (q - q_n - dt v_n) + c m (q - q_n)/dt + m g e2 + dPi_b/dq(q_mid)
 *     + sum_e dS_e [Nm_e DD1_e + Q_e DD2_e] = 0,
 *   D1_e(q) - 1 - eps_bar_e - (2 Nm_e - N_n,e)/EA = 0,   D2_e(q) = 0,
 * with D1 + i D2 = (r_{e+1} - r_e) . (t, n)(tm) / (dS sinc(d)) (axial and shear strain
 * measures), DD the discrete gradients (D(q_{n+1}) - D(q_n) = DD . (q_{n+1} - q_n)
 * exactly), Nm the mean axial force and Q the shear multiplier.  The unknown slots of an
 * element hold the mean internal force fm = Nm u1 + Q u2 (global components), so the
 * translation rows stay -fm, +fm and the band stays kl = ku = 5. */
static int assemble_ec(rod_priv *P, const double *u, double dt, const double *eb,
                       const double *ks, double *R, lce_band *J, double *rn)
{
    const int n = P->n;
    const double ia = 1.0 / P->a, L = P->L, c2 = 2.0 / (dt * dt);
    const double *u0 = P->u_acc;
    double fmax = 0.0, mmax = 0.0;
    if (J) lce_band_zero(J);
    memset(R, 0, (size_t)P->N * sizeof *R);
    for (int i = 0; i <= n; i++)
        for (int d = 0; d < 3; d++) {
            int row = 5 * i + d;
            double mass = d < 2 ? P->m[i] : P->Jr[i], cd = d < 2 ? P->c : 0.0;
            double dq = u[row] - u0[row];
            R[row] += mass * (c2 * (dq - dt * P->v_acc[3 * i + d]) + cd * dq / dt);
            if (d == 1) R[row] += mass * P->g;
            if (J) lce_band_add(J, row, row, mass * (c2 + cd / dt));
        }
    /* translational mass: lumped m_i minus the coupling moved off-diagonal, MASS_MIX
     * times the consistent linear-element mass dS/6 [[2, 1], [1, 2]] (constant, SPD) */
    for (int e = 0; e < n; e++) {
        const double mo = MASS_MIX * P->ds[e] / 6.0;
        for (int d = 0; d < 2; d++) {
            const int a = 5 * e + d, b = a + 5;
            double za = c2 * (u[a] - u0[a] - dt * P->v_acc[3 * e + d]) + P->c * (u[a] - u0[a]) / dt;
            double zb = c2 * (u[b] - u0[b] - dt * P->v_acc[3 * e + 3 + d]) + P->c * (u[b] - u0[b]) / dt;
            R[a] += mo * (zb - za);
            R[b] += mo * (za - zb);
            if (J) {
                double k = mo * (c2 + P->c / dt);
                lce_band_add(J, a, b, k);
                lce_band_add(J, b, a, k);
                lce_band_add(J, a, a, -k);
                lce_band_add(J, b, b, -k);
            }
        }
    }
    for (int e = 0; e < n; e++) {
        const int ra = 5 * e, rb = ra + 5, ta = ra + 2, tb = rb + 2, fr = ra + 3;
        const double ds = P->ds[e];
        const double f[2] = {u[fr], u[fr + 1]};
        /* start-of-step element quantities (prep_step) and the new element angles */
        const double *p0 = P->pre + PRE * e;
        const double m0 = p0[0], d0 = p0[1], h0 = p0[2], t0[2] = {p0[3], p0[4]};
        const double m1 = 0.5 * (u[ta] + u[tb]), d1 = 0.5 * (u[tb] - u[ta]);
        double s, sp, spp;
        sinc3(d1, &s, &sp, &spp);
        const double h1 = 1.0 / s, h1p = -sp / (s * s);
        const double t1[2] = {cos(m1), sin(m1)}, n1[2] = {-t1[1], t1[0]};
        /* quantities only the Jacobian needs (theta-derivatives) are skipped in the
         * residual-only calls of modified Newton (jac = 0) */
        const int jac = J != NULL;
        chord k1;   /* c = sinc(d1) t(m1) and its theta-derivatives (as chord_eval) */
        for (int j = 0; j < 2; j++) {
            k1.c[j] = s * t1[j];
            k1.ca[j] = 0.5 * (s * n1[j] - sp * t1[j]);
            k1.cb[j] = 0.5 * (s * n1[j] + sp * t1[j]);
        }
        const double c0[2] = {t0[0] / h0, t0[1] / h0};
        /* w1 = h t, w2 = h n at n+1, their theta-derivatives (k = a, b) */
        double w1[2], w2[2], w1k[2][2], w2k[2][2];
        for (int j = 0; j < 2; j++) {
            w1[j] = h1 * t1[j];
            w1k[0][j] = 0.5 * (h1 * n1[j] - h1p * t1[j]);
            w1k[1][j] = 0.5 * (h1 * n1[j] + h1p * t1[j]);
        }
        rot90(w1, w2);
        rot90(w1k[0], w2k[0]);
        rot90(w1k[1], w2k[1]);
        /* mean w1, u1 = wb/|wb|^2, u2 = R90 u1; Nm = f.u1, Q = f.u2 */
        double wb[2] = {0.5 * (h0 * t0[0] + w1[0]), 0.5 * (h0 * t0[1] + w1[1])};
        double W2 = dot2(wb, wb), u1[2] = {wb[0] / W2, wb[1] / W2}, u2[2];
        rot90(u1, u2);
        double u1k[2][2] = {{0}}, u2k[2][2] = {{0}};
        for (int k = 0; jac && k < 2; k++) {
            double pw = 0.5 * dot2(wb, w1k[k]);
            for (int j = 0; j < 2; j++)
                u1k[k][j] = 0.5 * w1k[k][j] / W2 - 2.0 * wb[j] * pw / (W2 * W2);
            rot90(u1k[k], u2k[k]);
        }
        const double Nm = dot2(f, u1), Q = dot2(f, u2);
        const double Nmk[2] = {dot2(f, u1k[0]), dot2(f, u1k[1])};
        const double Qk[2] = {dot2(f, u2k[0]), dot2(f, u2k[1])};
        const double Nn = P->N_acc[e], lam0 = p0[5];
        const double lam1 = 1.0 + eb[e] + (2 * Nm - Nn) * ia;
        /* dbar = mean of r_{e+1} - r_e on the constraint manifold */
        double db[2], dbk[2][2], dbN[2];
        for (int j = 0; j < 2; j++) {
            db[j] = 0.5 * ds * (lam0 * c0[j] + lam1 * k1.c[j]);
            dbN[j] = ds * k1.c[j] * ia;   /* d dbar / d Nm */
            dbk[0][j] = 0.5 * ds * lam1 * k1.ca[j] + dbN[j] * Nmk[0];
            dbk[1][j] = 0.5 * ds * lam1 * k1.cb[j] + dbN[j] * Nmk[1];
        }
        /* discrete gradient of w: What_jk = (-/+ P_j + Q_j)/2 */
        double H, H1 = 0.0;
        hdiv(d0, d1, &H, jac ? &H1 : NULL);
        const double phi = 0.5 * (m1 - m0);
        double sg, sg1, sg2;
        sinc3(phi, &sg, &sg1, &sg2);
        /* t((m0 + m1)/2) = (t0 + t1)/|t0 + t1| while |m1 - m0| < 2 pi/3 */
        double tm[2] = {t0[0] + t1[0], t0[1] + t1[1]}, tq = dot2(tm, tm);
        if (tq > 1.0) {
            tq = 1.0 / sqrt(tq);
            tm[0] *= tq;
            tm[1] *= tq;
        } else {
            const double mm = 0.5 * (m0 + m1);
            tm[0] = cos(mm);
            tm[1] = sin(mm);
        }
        double nm[2];
        rot90(tm, nm);
        const double hb = 0.5 * (h0 + h1);
        double tb_[2] = {0.5 * (t0[0] + t1[0]), 0.5 * (t0[1] + t1[1])}, nb[2];
        rot90(tb_, nb);
        double Pj[2][2], Qj[2][2], dPm[2][2], dPd[2][2], dQm[2][2], dQd[2][2];
        for (int j = 0; j < 2; j++) {
            Pj[0][j] = H * tb_[j];
            Qj[0][j] = hb * sg * nm[j];
            Pj[1][j] = H * nb[j];
            Qj[1][j] = -hb * sg * tm[j];
        }
        for (int j = 0; jac && j < 2; j++) {
            dPm[0][j] = 0.5 * H * n1[j];
            dPd[0][j] = H1 * tb_[j];
            dQm[0][j] = 0.5 * hb * (sg1 * nm[j] - sg * tm[j]);
            dQd[0][j] = 0.5 * h1p * sg * nm[j];
            dPm[1][j] = -0.5 * H * t1[j];
            dPd[1][j] = H1 * nb[j];
            dQm[1][j] = -0.5 * hb * (sg1 * tm[j] + sg * nm[j]);
            dQd[1][j] = -0.5 * h1p * sg * tm[j];
        }
        /* What[j][k], and d What[j][k] / d theta_l */
        double Wh[2][2][2], dWh[2][2][2][2];
        for (int j = 0; j < 2; j++)
            for (int k = 0; k < 2; k++) {
                double sk = k ? 1.0 : -1.0;
                for (int x = 0; x < 2; x++) {
                    Wh[j][k][x] = 0.5 * (sk * Pj[j][x] + Qj[j][x]);
                    for (int l = 0; jac && l < 2; l++) {
                        double sl = l ? 1.0 : -1.0;
                        double dP = 0.5 * dPm[j][x] + 0.5 * sl * dPd[j][x];
                        double dQ = 0.5 * dQm[j][x] + 0.5 * sl * dQd[j][x];
                        dWh[j][k][l][x] = 0.5 * (sk * dP + dQ);
                    }
                }
            }
        /* bending (11) at the midpoint: Pi_b quadratic, its midpoint gradient is exact */
        /* kappa_s at the step midpoint too: second order when the light changes it */
        const double Mt = 0.5 * (u[tb] - u[ta] + u0[tb] - u0[ta]) / ds - 0.5 * (ks[e] + P->ks_acc[e]) * L;
        if (fabs(f[0]) > fmax) fmax = fabs(f[0]);
        if (fabs(f[1]) > fmax) fmax = fabs(f[1]);
        if (fabs(Mt) + fabs(u[tb] - u[ta]) / ds > mmax) mmax = fabs(Mt) + fabs(u[tb] - u[ta]) / ds;
        for (int d = 0; d < 2; d++) {
            R[ra + d] -= f[d];
            R[rb + d] += f[d];
        }
        const int th[2] = {ta, tb};
        double G[2];
        for (int k = 0; k < 2; k++) {
            double a1 = dot2(db, Wh[0][k]), a2 = dot2(db, Wh[1][k]);
            G[k] = Nm * a1 + Q * a2;
        }
        R[ta] += -Mt + G[0];
        R[tb] += Mt + G[1];
        const double dr[2] = {u[rb] - u[ra], u[rb + 1] - u[ra + 1]};
        R[fr] = dot2(dr, w1) / ds - 1.0 - eb[e] - (2 * Nm - Nn) * ia;
        R[fr + 1] = dot2(dr, w2) / ds;
        if (!J) continue;
        for (int d = 0; d < 2; d++) {
            lce_band_add(J, ra + d, fr + d, -1.0);
            lce_band_add(J, rb + d, fr + d, 1.0);
            lce_band_add(J, fr, ra + d, -w1[d] / ds);
            lce_band_add(J, fr, rb + d, w1[d] / ds);
            lce_band_add(J, fr + 1, ra + d, -w2[d] / ds);
            lce_band_add(J, fr + 1, rb + d, w2[d] / ds);
            lce_band_add(J, fr, fr + d, -2.0 * ia * u1[d]);
        }
        const double kb = 0.5 / ds;
        lce_band_add(J, ta, ta, kb);
        lce_band_add(J, tb, tb, kb);
        lce_band_add(J, ta, tb, -kb);
        lce_band_add(J, tb, ta, -kb);
        for (int k = 0; k < 2; k++) {
            double a1 = dot2(db, Wh[0][k]), a2 = dot2(db, Wh[1][k]);
            for (int l = 0; l < 2; l++) {
                double v = Nmk[l] * a1 + Qk[l] * a2
                           + Nm * (dot2(dbk[l], Wh[0][k]) + dot2(db, dWh[0][k][l]))
                           + Q * (dot2(dbk[l], Wh[1][k]) + dot2(db, dWh[1][k][l]));
                lce_band_add(J, th[k], th[l], v);
            }
            double cw = Nm * dot2(dbN, Wh[0][k]) + Q * dot2(dbN, Wh[1][k]);
            for (int d = 0; d < 2; d++)
                lce_band_add(J, th[k], fr + d, u1[d] * (a1 + cw) + u2[d] * a2);
            lce_band_add(J, fr, th[k], dot2(dr, w1k[k]) / ds - 2.0 * ia * Nmk[k]);
            lce_band_add(J, fr + 1, th[k], dot2(dr, w2k[k]) / ds);
        }
    }
    return finish_rows(P, u, R, J, fmax, mmax, rn);
}

/* Axial strain measure D1 - 1 of element e at state u (for N_n = EA (D1 - 1 - eps_bar)). */
static double axial_strain(const rod_priv *P, const double *u, int e)
{
    chord k;
    chord_eval(u[5 * e + 2], u[5 * e + 7], &k);
    double dr[2] = {u[5 * e + 5] - u[5 * e], u[5 * e + 6] - u[5 * e + 1]};
    return dot2(dr, k.c) / (P->ds[e] * dot2(k.c, k.c)) - 1.0;
}

/* Start-of-step element data of the Newmark step, constant over its Newton solve:
 * mean angle m0, half turning d0, h0 = 1/sinc(d0), t(m0), lambda_n. */
static void prep_step(rod_priv *P)
{
    const double *u0 = P->u_acc;
    for (int e = 0; e < P->n; e++) {
        double *p0 = P->pre + PRE * e, hp, hpp;
        p0[0] = 0.5 * (u0[5 * e + 2] + u0[5 * e + 7]);
        p0[1] = 0.5 * (u0[5 * e + 7] - u0[5 * e + 2]);
        hinv(p0[1], &p0[2], &hp, &hpp);
        p0[3] = cos(p0[0]);
        p0[4] = sin(p0[0]);
        p0[5] = 1.0 + P->eb_acc[e] + P->N_acc[e] / P->a;
    }
}

static int evaluate(rod_priv *P, const double *u, int dyn, double dt, const double *eb,
                    const double *ks, double *R, lce_band *J, double *rn)
{
    return dyn ? assemble_ec(P, u, dt, eb, ks, R, J, rn) : assemble(P, u, eb, ks, R, J, rn);
}

/* Scaled max-norm of an update: positions and angles absolute, forces relative. */
static double du_norm(const rod_priv *P, const double *du, const double *u)
{
    double fmax = 0.0, r = 0.0;
    for (int e = 0; e < P->n; e++) {
        if (fabs(u[5 * e + 3]) > fmax) fmax = fabs(u[5 * e + 3]);
        if (fabs(u[5 * e + 4]) > fmax) fmax = fabs(u[5 * e + 4]);
    }
    const double wf = 1.0 / (1.0 + fmax);
    for (int i = 0, d = 0; i < P->N; i++, d = d == 4 ? 0 : d + 1) {   /* d = i % 5 */
        const double v = fabs(du[i]) * (d < 3 ? 1.0 : wf);
        if (v > r) r = v;
    }
    return r;
}

/* Band LU of the Jacobian at P->u: assembled here unless the last evaluation left it. */
static int refactor(lce_rod *r, rod_priv *P, int dyn, double dt, const double *eb,
                    const double *ks, double *rn)
{
    if (!P->j_at_u) {
        int rc = evaluate(P, P->u, dyn, dt, eb, ks, P->R, P->J, rn);
        if (rc) return rc;
    }
    P->j_at_u = 0;
    P->lu_ok = 0;
    r->n_factor++;
    if (lce_band_factor(P->J) != 0) return LCE_ELAPACK;
    P->lu_ok = 1;
    P->lu_dyn = dyn;
    P->lu_dt = dt;
    return LCE_OK;
}

/* Newton from P->u with the stopping test of the file header.  Modified Newton: the LU
 * factors of an earlier Jacobian (earlier iterate, split call or step with the same
 * mode and dt) are reused while the full step they give contracts by <= RHO_REUSE
 * (ratio of successive updates, or of residuals for the first update of a solve) and
 * reduces the residual; otherwise the Jacobian is refactored at the current iterate
 * and a true Newton step with line search is taken.  The converged state is the same
 * to the tolerance: the stopping test is unchanged, and with contraction rho the
 * error after the last update is <= rho/(1 - rho) TOL_DU (quasi-quadratic Newton
 * leaves ~TOL_DU^2).  r->true_newton = 1 refactors at every iterate.
 * *iters counts linear solves; r->n_factor factorizations; residuals go to r. */
static int newton(lce_rod *r, rod_priv *P, int dyn, double dt, const double *eb,
                  const double *ks, int *iters)
{
    double rn, rt, dn_prev = -1.0;
    /* the quasi-static Jacobian does not depend on dt; the dynamic one does, but steps
     * that land on output times differ from dt by a few ulps, which changes it by
     * ~1e-15 relative: such factors stay (they only precondition; R is exact) */
    if (P->lu_ok && (P->lu_dyn != dyn || (dyn && fabs(P->lu_dt - dt) > 1e-9 * dt))) P->lu_ok = 0;
    int want_j = r->true_newton || !P->lu_ok, rc = LCE_OK;
    if (P->r_at_u && !want_j)
        rn = P->rn_u;
    else
        rc = evaluate(P, P->u, dyn, dt, eb, ks, P->R, want_j ? P->J : NULL, &rn);
    P->r_at_u = 0;
    if (want_j) P->lu_ok = 0;
    P->j_at_u = want_j && rc == LCE_OK;
    r->n_hist = 0;
    if (rc) return rc;
    r->res_hist[r->n_hist++] = rn;
    for (int it = 0; it < MAXIT; it++) {
        r->residual = rn;
        if (rn <= TOL_R) return LCE_OK;
        int fresh = 0;
        if (!P->lu_ok || r->true_newton) {
            rc = refactor(r, P, dyn, dt, eb, ks, &rn);
            if (rc) return rc;
            fresh = 1;
        }
        (*iters)++;
        r->n_solve++;
        for (int i = 0; i < P->N; i++) P->du[i] = -P->R[i];
        if (lce_band_solve(P->J, P->du, 1, P->N) != 0) return LCE_ELAPACK;
        double dn = du_norm(P, P->du, P->u), alpha = 1.0;
        int ok = 0;
        if (!fresh) {   /* reused factors: full step, kept only if it contracts */
            for (int i = 0; i < P->N; i++) P->ut[i] = P->u[i] + P->du[i];
            rc = evaluate(P, P->ut, dyn, dt, eb, ks, P->R, NULL, &rt);
            double rho = dn_prev > 0 ? dn / dn_prev : rt / rn;
            if (rc == LCE_OK && ((rho <= RHO_REUSE && rt <= (1.0 - 1e-4) * rn) ||
                                 rt <= TOL_R || (dn <= TOL_DU && rt <= 10.0 * rn)))
                ok = 1;
            else {   /* refactor at the current iterate (R is recomputed there) */
                P->lu_ok = 0;
                dn_prev = -1.0;
                continue;
            }
        } else {
            /* J is assembled at the trial points only when it will be factored next */
            lce_band *Jt = r->true_newton ? P->J : NULL;
            for (int ls = 0; ls <= MAXLS; ls++) {
                for (int i = 0; i < P->N; i++) P->ut[i] = P->u[i] + alpha * P->du[i];
                rc = evaluate(P, P->ut, dyn, dt, eb, ks, P->R, Jt, &rt);
                if (Jt) P->lu_ok = 0;
                if (rc == LCE_OK && (rt <= (1.0 - 1e-4 * alpha) * rn || rt <= TOL_R ||
                                     alpha * dn <= TOL_DU)) {
                    ok = 1;
                    break;
                }
                alpha *= 0.5;
            }
            P->j_at_u = Jt != NULL && ok;
        }
        if (!ok) return rc ? rc : LCE_ENEWTON;
        double *t = P->u;
        P->u = P->ut;
        P->ut = t;
        rn = rt;
        if (r->n_hist < LCE_ROD_HIST) r->res_hist[r->n_hist++] = rn;
        if (alpha * dn <= TOL_DU) {
            r->residual = rn;
            return LCE_OK;
        }
        dn_prev = alpha == 1.0 ? dn : -1.0;
    }
    r->residual = rn;
    return LCE_ENEWTON;
}

/* ---- output ------------------------------------------------------------------------- */

/* theta at the cross-sections of a linear-theta element state u */
static void sections_linear(const lce_rod *r, const double *u, double *thq)
{
    for (int e = 0; e < r->n_s; e++)
        for (int q = 0; q < r->nq; q++)
            thq[r->nq * e + q] = (1.0 - r->xi[q]) * u[5 * e + 2] + r->xi[q] * u[5 * e + 7];
}

static void publish(lce_rod *r, rod_priv *P, const double *eb, const double *ks)
{
    const int n = P->n;
    const double L = P->L, T0 = P->T0;
    const double *u = P->u;
    double ek = 0.0, ee = 0.0, eg = 0.0;
    for (int i = 0; i <= n; i++) {
        r->x[i] = u[5 * i] * L;
        r->y[i] = u[5 * i + 1] * L;
        r->theta[i] = u[5 * i + 2];
        const double *v = P->v + 3 * i, *a = P->acc + 3 * i;
        r->vx[i] = v[0] * L / T0;
        r->vy[i] = v[1] * L / T0;
        r->omega[i] = v[2] / T0;
        r->ax[i] = a[0] * L / (T0 * T0);
        r->ay[i] = a[1] * L / (T0 * T0);
        r->alpha[i] = a[2] / (T0 * T0);
        ek += 0.5 * (P->m[i] * (v[0] * v[0] + v[1] * v[1]) + P->Jr[i] * v[2] * v[2]);
        if (i < n) {   /* off-diagonal part of the mass: -mo |v_i - v_{i+1}|^2 / 2 */
            double mo = MASS_MIX * P->ds[i] / 6.0, ex = v[0] - v[3], ey = v[1] - v[4];
            ek -= 0.5 * mo * (ex * ex + ey * ey);
        }
        eg += P->m[i] * P->g * u[5 * i + 1];
    }
    for (int e = 0; e < n; e++) {
        const double *f = u + 5 * e + 3, ds = P->ds[e];
        chord k;
        chord_eval(u[5 * e + 2], u[5 * e + 7], &k);
        double kap = (u[5 * e + 7] - u[5 * e + 2]) / ds, Mt = kap - ks[e] * L;
        double fc = dot2(f, k.c), fe[2] = {f[0], f[1]};
        if (P->dyn) {   /* force at t_{n+1}: (N c + Q c_perp)/|c|^2 */
            double cc = dot2(k.c, k.c);
            fc = P->N_cur[e];
            fe[0] = (fc * k.c[0] - P->Q_cur[e] * k.c[1]) / cc;
            fe[1] = (fc * k.c[1] + P->Q_cur[e] * k.c[0]) / cc;
        }
        r->fx[e] = fe[0] * P->Fs;
        r->fy[e] = fe[1] * P->Fs;
        r->stretch[e] = 1.0 + eb[e] + fc / P->a;
        r->kappa[e] = kap / L;
        r->M[e] = Mt * P->Es;
        ee += ds * (0.5 * Mt * Mt + 0.5 * fc * fc / P->a);
    }
    if (!P->hi) sections_linear(r, u, P->thq);
    memcpy(r->theta_q, P->thq, (size_t)(r->nq * n) * sizeof(double));
    r->E_kin = ek * P->Es;
    r->E_el = ee * P->Es;
    r->E_grav = eg * P->Es;
}


/* ---- life cycle --------------------------------------------------------------------- */

lce_rod *lce_rod_alloc(const lce_params *p, const double *S, int n_s)
{
    if (!p || !S || n_s < 1) return NULL;
    for (int i = 0; i < n_s; i++) if (!(S[i + 1] > S[i])) return NULL;
    if (!(p->L > 0 && p->h > 0 && p->w > 0 && p->E > 0 && p->rho > 0)) return NULL;
    lce_rod *r = calloc(1, sizeof *r);
    rod_priv *P = calloc(1, sizeof *P);
    if (!r || !P) { free(r); free(P); return NULL; }
    r->priv = P;
    r->p = p;
    r->n_s = n_s;
    const int n = n_s, N = 5 * n + 3, nn = n + 1;
    P->n = n;
    P->N = N;
    double **nodal[] = {&r->S, &r->x, &r->y, &r->theta, &r->vx, &r->vy, &r->omega,
                        &r->ax, &r->ay, &r->alpha, &P->m, &P->Jr};
    double **elem[] = {&r->fx, &r->fy, &r->stretch, &r->kappa, &r->M, &P->ds, &P->eb_acc,
                       &P->ks_acc, &P->eb_cur, &P->ks_cur, &P->eb_sub, &P->ks_sub,
                       &P->N_cur, &P->Q_cur, &P->N_acc, &P->Q_acc};
    double **full[] = {&P->u, &P->u_acc, &P->R, &P->du, &P->ut, &P->uh1, &P->uh2};
    double **node3[] = {&P->v, &P->acc, &P->v_acc, &P->a_acc};
    int fail = 0;
    for (size_t k = 0; k < sizeof nodal / sizeof *nodal; k++)
        fail |= !(*nodal[k] = calloc((size_t)nn, sizeof(double)));
    for (size_t k = 0; k < sizeof elem / sizeof *elem; k++)
        fail |= !(*elem[k] = calloc((size_t)n, sizeof(double)));
    for (size_t k = 0; k < sizeof full / sizeof *full; k++)
        fail |= !(*full[k] = calloc((size_t)N, sizeof(double)));
    for (size_t k = 0; k < sizeof node3 / sizeof *node3; k++)
        fail |= !(*node3[k] = calloc((size_t)(3 * nn), sizeof(double)));
    fail |= !(P->pre = calloc((size_t)(PRE * n), sizeof(double)));
    r->nq = p->quad_s == 2 ? 2 : 1;
    const size_t nqn = (size_t)(r->nq * n);
    fail |= !(r->theta_q = calloc(nqn, sizeof(double))) | !(P->ebq = calloc(nqn, sizeof(double))) |
            !(P->ksq = calloc(nqn, sizeof(double))) | !(P->thq = calloc(nqn, sizeof(double))) |
            !(P->thq_acc = calloc(nqn, sizeof(double)));
    P->J = lce_band_alloc(N, KB, KB);
    if (fail || !P->J) { lce_rod_free(r); return NULL; }

    const double L = p->L, A = lce_area(p), I = lce_inertia(p), EI = p->E * I;
    P->L = L;
    P->T0 = sqrt(p->rho * A * L * L * L * L / EI);
    P->Fs = EI / (L * L);
    P->Es = EI / L;
    P->a = p->E * A / P->Fs;
    P->g = p->gravity * P->T0 * P->T0 / L;
    P->c = p->damping * P->T0;
    P->clamp_end = p->bc == LCE_BC_CLAMPED_CLAMPED;
    P->dyn = p->inertia != 0;
    memcpy(r->S, S, (size_t)nn * sizeof *S);
    for (int e = 0; e < n; e++) {
        P->ds[e] = (S[e + 1] - S[e]) / L;
        P->m[e] += 0.5 * P->ds[e];
        P->m[e + 1] += 0.5 * P->ds[e];
    }
    for (int i = 0; i <= n; i++) P->Jr[i] = P->m[i] * I / (A * L * L);
    /* initial state: arc of end angle tip_angle0 (straight for clamped-clamped) */
    double k0 = P->clamp_end ? 0.0 : p->tip_angle0;  /* scaled curvature kappa0 L */
    for (int i = 0; i <= n; i++) {
        double s = (S[i] - S[0]) / L, th = k0 * s;
        P->u_acc[5 * i + 2] = th;
        if (fabs(k0) < 1e-8) {
            P->u_acc[5 * i] = s - k0 * k0 * s * s * s / 6;
            P->u_acc[5 * i + 1] = k0 * s * s / 2;
        } else {
            P->u_acc[5 * i] = sin(th) / k0;
            P->u_acc[5 * i + 1] = (1 - cos(th)) / k0;
        }
    }
    /* the spontaneous state at t = 0 is eps_bar = kappa_s = 0 (eb_acc, ks_acc from
     * calloc): the arc is held, and publish() reports E_el = EI kappa0^2 L / 2 */
    memcpy(P->u, P->u_acc, (size_t)N * sizeof *P->u);
    memcpy(P->eb_cur, P->eb_acc, (size_t)n * sizeof(double));
    memcpy(P->ks_cur, P->ks_acc, (size_t)n * sizeof(double));
    if (r->nq == 1) r->xi[0] = 0.5;
    else {
        r->xi[0] = 0.5 - 0.5 / sqrt(3.0);
        r->xi[1] = 0.5 + 0.5 / sqrt(3.0);
    }
    sections_linear(r, P->u_acc, P->thq_acc);   /* the arc: theta linear in S */
    memcpy(P->thq, P->thq_acc, nqn * sizeof(double));
    P->need_init = P->dyn;
    P->fresh = 1;
    lce_rod_set_method(r, LCE_ROD_AUTO);
    publish(r, P, P->eb_acc, P->ks_acc);
    r->load_substeps = 1;
    return r;
}

void lce_rod_free(lce_rod *r)
{
    if (!r) return;
    rod_priv *P = r->priv;
    double *all[] = {r->S, r->x, r->y, r->theta, r->vx, r->vy, r->omega, r->ax, r->ay,
                     r->alpha, r->fx, r->fy, r->stretch, r->kappa, r->M, r->theta_q};
    for (size_t k = 0; k < sizeof all / sizeof *all; k++) free(all[k]);
    if (P) {
        double *pa[] = {P->ds, P->m, P->Jr, P->u, P->u_acc, P->v, P->acc, P->v_acc,
                        P->a_acc, P->R, P->du, P->ut, P->uh1, P->uh2, P->eb_acc, P->ks_acc, P->eb_cur,
                        P->ks_cur, P->eb_sub, P->ks_sub, P->N_cur, P->Q_cur, P->N_acc,
                        P->Q_acc, P->pre, P->ebq, P->ksq, P->thq, P->thq_acc};
        for (size_t k = 0; k < sizeof pa / sizeof *pa; k++) free(pa[k]);
        lce_band_free(P->J);
        free(P);
    }
    free(r);
}

/* Velocities, mean accelerations and forces at n+1 from the converged step. */
static void finish_dynamic(rod_priv *P, double dt, const double *eb)
{
    for (int i = 0; i <= P->n; i++)
        for (int d = 0; d < 3; d++) {
            int j = 3 * i + d;
            P->v[j] = 2.0 * (P->u[5 * i + d] - P->u_acc[5 * i + d]) / dt - P->v_acc[j];
            P->acc[j] = (P->v[j] - P->v_acc[j]) / dt;
        }
    for (int e = 0; e < P->n; e++) {
        P->N_cur[e] = P->a * (axial_strain(P, P->u, e) - eb[e]);
        /* shear multiplier Q = fm . u2 with u2 from the mean frame (as in assemble_ec) */
        const double *u0 = P->u_acc, *u = P->u;
        double h0, h1, x, y;
        hinv(0.5 * (u0[5 * e + 7] - u0[5 * e + 2]), &h0, &x, &y);
        hinv(0.5 * (u[5 * e + 7] - u[5 * e + 2]), &h1, &x, &y);
        double m0 = 0.5 * (u0[5 * e + 2] + u0[5 * e + 7]), m1 = 0.5 * (u[5 * e + 2] + u[5 * e + 7]);
        double wb[2] = {0.5 * (h0 * cos(m0) + h1 * cos(m1)), 0.5 * (h0 * sin(m0) + h1 * sin(m1))};
        double W2 = dot2(wb, wb);
        P->Q_cur[e] = (-u[5 * e + 3] * wb[1] + u[5 * e + 4] * wb[0]) / W2;
    }
}

/* Better start for Newton when inputs and motion are smooth in time: extrapolation of
 * the last accepted iterates to t + dt.  Quasi-static: quadratic (three iterates, error
 * O(dt^3) against O(dt^2) for q_n).  Dynamic: the plain start q_n + dt v_n with the
 * angles replaced by their linear extrapolation -- the iterates carry the step-to-step
 * jitter of the unresolved modes, which quadratic weights (3, -3, 1) amplify more than
 * linear ones (2, -1), and the angular velocity rings with period 2 while the
 * translational one hardly does (measured on oscill: 14% fewer Newton iterations than
 * the quadratic candidate).  Used only if its residual is smaller than that of the plain
 * start (input jumps, light switching then fall back); the residual is kept for
 * Newton's first test.  Changes the iteration count only, not the converged state. */
static void predict(rod_priv *P, int dyn, double dts, const double *eb, const double *ks)
{
    const double h1 = P->hh1, h2 = P->hh2, t = dts;
    if (!(h1 > 0 && t > 0) || (!dyn && !(h2 > 0))) return;
    double l0 = 1.0 + t / h1, l1 = -t / h1, l2 = 0.0;
    if (!dyn) {
        l0 = (t + h1) * (t + h1 + h2) / (h1 * (h1 + h2));
        l1 = -t * (t + h1 + h2) / (h1 * h2);
        l2 = t * (t + h1) / ((h1 + h2) * h2);
    }
    double r0, r1;
    if (evaluate(P, P->u, dyn, dts, eb, ks, P->R, NULL, &r0) != LCE_OK) return;
    if (dyn) {
        memcpy(P->ut, P->u, (size_t)P->N * sizeof *P->ut);
        for (int i = 2; i < P->N; i += 5) P->ut[i] = l0 * P->u_acc[i] + l1 * P->uh1[i];
    } else
        for (int i = 0; i < P->N; i++)
            P->ut[i] = l0 * P->u_acc[i] + l1 * P->uh1[i] + l2 * P->uh2[i];
    if (evaluate(P, P->ut, dyn, dts, eb, ks, P->du, NULL, &r1) == LCE_OK && r1 < r0) {
        double *x = P->u;
        P->u = P->ut;
        P->ut = x;
        x = P->R;
        P->R = P->du;
        P->du = x;
        r0 = r1;
    }
    P->rn_u = r0;
    P->r_at_u = 1;
}

/* ---- step methods (selected once at alloc, see rod.h) ------------------------------ */

typedef int (*rod_solve_fn)(lce_rod *r, rod_priv *P, double dts, const double *eb,
                            const double *ks, int *iters);
typedef struct rod_method {
    const char *name;
    rod_solve_fn solve;
    int dyn;           /* uses inertia (Newmark) */
} rod_method;

/* Order-4 element (below): theta at local coordinate xi of an element from angle ta
 * (length ds, section values k1, k2 of kappa_s at the Gauss points; k ds an angle). */
static inline double cf4_theta(double ds, double k1, double k2, double ta, double xi)
{
    return ta + ds * (0.5 * (k1 + k2) * xi + 0.5 * sqrt(3.0) * (k2 - k1) * (xi * xi - xi));
}

/* One order-4 element over [0, xi] (e1, e2: eps_bar at the Gauss points): the position
 * increment (dx, dy) by 3-point Gauss on [0, xi] and theta(xi). */
static void cf4_partial(double ds, double k1, double k2, double e1, double e2, double ta,
                        double xi, double *dx, double *dy, double *th)
{
    static const double G3X[3] = {0.11270166537925831, 0.5, 0.88729833462074169};
    static const double G3W[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
    const double eb = 0.5 * (e1 + e2), de = sqrt(3.0) * (e2 - e1);
    double x = 0.0, y = 0.0;
    for (int g = 0; g < 3; g++) {
        const double z = xi * G3X[g], t = cf4_theta(ds, k1, k2, ta, z);
        const double w = xi * G3W[g] * ds * (1.0 + eb + de * (z - 0.5));
        x += w * cos(t);
        y += w * sin(t);
    }
    *dx = x;
    *dy = y;
    *th = cf4_theta(ds, k1, k2, ta, xi);
}

/* Closed form of 4th order along S (quad_s = 2, EXACT_CF): with f = 0, eqs. (6)-(7) are
 * theta' = kappa_s, r' = (1 + eps_bar) t(theta).  On each element kappa_s and eps_bar are
 * interpolated linearly through their values at the two Gauss sections xi+-, so
 *   theta(xi) = theta_a + dS [kbar xi + sqrt(3) (k2 - k1) (xi^2 - xi)/2],
 *   theta_b = theta_a + dS kbar   (2-point Gauss: exact for cubic kappa_s),
 * and r_b - r_a = dS int_0^1 (1 + eps) t(theta) dxi by 3-point Gauss.  The interpolation
 * error of theta is odd about the element midpoint, so it cancels in both rules at leading
 * order: tip error O(dS^4) (measured in test_rod.c).  The light sees theta(xi+-).  A
 * uniform kappa_s is no longer integrated exactly (3-point Gauss on the arc: relative
 * error ~ (dS kappa)^6/2e6, 6e-12 at dS kappa = 0.15). */
static int solve_exact_cf4(lce_rod *r, rod_priv *P)
{
    const double L = P->L;
    double *u = P->u;
    u[0] = u[1] = u[2] = 0.0;
    int finite = 1;
    for (int e = 0; e < P->n; e++) {
        const int a = 5 * e;
        const double ds = P->ds[e], k1 = P->ksq[2 * e] * L, k2 = P->ksq[2 * e + 1] * L;
        double dx, dy, thb;
        cf4_partial(ds, k1, k2, P->ebq[2 * e], P->ebq[2 * e + 1], u[a + 2], 1.0, &dx, &dy, &thb);
        u[a + 3] = u[a + 4] = 0.0;
        u[a + 5] = u[a] + dx;
        u[a + 6] = u[a + 1] + dy;
        u[a + 7] = thb;                                 /* 2-point Gauss of kappa_s */
        for (int q = 0; q < 2; q++) P->thq[2 * e + q] = cf4_theta(ds, k1, k2, u[a + 2], r->xi[q]);
        finite &= isfinite(u[a + 5]) && isfinite(u[a + 6]) && isfinite(u[a + 7]);
    }
    r->n_hist = 1;
    r->res_hist[0] = 0.0;
    r->residual = 0.0;
    return finite ? LCE_OK : LCE_ENAN;
}

/* Quasi-static clamped-free without gravity: the translation rows (8) with f_n = 0 at
 * the free end give f_e = 0 for every element (f' = 0, f(L) = 0), hence M_e = 0 by the
 * rotation rows (9), kappa_e = kappa_s_e by (11), theta by cumulative sums and r by the
 * chord sums of (6) with lambda_e = 1 + eps_bar_e.  This is the discrete solution the
 * Newton path converges to (same equations, no iteration): tested to round-off. */
static int solve_exact_cf(lce_rod *r, rod_priv *P, double dts, const double *eb,
                          const double *ks, int *iters)
{
    (void)dts;
    (void)iters;
    double *u = P->u;
    if (P->hi) return solve_exact_cf4(r, P);
    const double L = P->L;
    u[0] = u[1] = u[2] = 0.0;
    int finite = 1;
    for (int e = 0; e < P->n; e++) {
        const int a = 5 * e;
        const double ds = P->ds[e], d = 0.5 * ds * ks[e] * L, tm = u[a + 2] + d;
        const double lam = (1.0 + eb[e]) * ds, sc = d * d < 1e-2 ? sinc_small(d) : sin(d) / d;
        u[a + 3] = u[a + 4] = 0.0;
        u[a + 7] = u[a + 2] + 2.0 * d;                 /* kappa_e = kappa_s_e, eq. (7) */
        u[a + 5] = u[a] + lam * sc * cos(tm);          /* eq. (6), exact chord */
        u[a + 6] = u[a + 1] + lam * sc * sin(tm);
        finite &= isfinite(u[a + 5]) && isfinite(u[a + 6]) && isfinite(u[a + 7]);
    }
    r->n_hist = 1;
    r->res_hist[0] = 0.0;
    r->residual = 0.0;
    return finite ? LCE_OK : LCE_ENAN;
}

/* Quasi-static Newton; failures from the last iterate are retried with 2, 4, ... MAXSUB
 * load increments of (eps_bar, kappa_s) from the accepted (equilibrium) state. */
static int solve_static(lce_rod *r, rod_priv *P, double dts, const double *eb,
                        const double *ks, int *iters)
{
    const int n = P->n, N = P->N;
    int rc = newton(r, P, 0, dts, eb, ks, iters);
    for (int nsub = 2; nsub <= MAXSUB && rc != LCE_OK; nsub *= 2) {
        memcpy(P->u, P->u_acc, (size_t)N * sizeof *P->u);
        P->lu_ok = 0;
        rc = LCE_OK;
        for (int j = 1; j <= nsub && rc == LCE_OK; j++) {
            double s = (double)j / nsub;
            for (int e = 0; e < n; e++) {
                P->eb_sub[e] = P->eb_acc[e] + s * (eb[e] - P->eb_acc[e]);
                P->ks_sub[e] = P->ks_acc[e] + s * (ks[e] - P->ks_acc[e]);
            }
            rc = newton(r, P, 0, dts, j == nsub ? eb : P->eb_sub, j == nsub ? ks : P->ks_sub,
                        iters);
        }
        r->load_substeps = nsub;
    }
    return rc;
}

/* Energy-conserving Newmark step; a failure is retried once from the start-of-step
 * positions with a fresh Jacobian. */
static int solve_newmark(lce_rod *r, rod_priv *P, double dts, const double *eb,
                         const double *ks, int *iters)
{
    int rc = newton(r, P, 1, dts, eb, ks, iters);
    if (rc != LCE_OK) {
        memcpy(P->u, P->u_acc, (size_t)P->N * sizeof *P->u);
        P->lu_ok = 0;
        rc = newton(r, P, 1, dts, eb, ks, iters);
    }
    return rc;
}

static const rod_method METHODS[] = {
    [LCE_ROD_EXACT_CF] = {"quasi-static-exact-f0", solve_exact_cf, 0},
    [LCE_ROD_STATIC] = {"quasi-static-newton", solve_static, 0},
    [LCE_ROD_NEWMARK] = {"newmark-energy-conserving", solve_newmark, 1},
};

static lce_rod_method default_method(const rod_priv *P, const lce_params *p)
{
    if (P->dyn) return LCE_ROD_NEWMARK;
    if (!P->clamp_end && p->gravity == 0.0) return LCE_ROD_EXACT_CF;
    return LCE_ROD_STATIC;
}

int lce_rod_set_method(lce_rod *r, lce_rod_method m)
{
    rod_priv *P = r->priv;
    if (m == LCE_ROD_AUTO) m = default_method(P, r->p);
    if (m < LCE_ROD_EXACT_CF || m > LCE_ROD_NEWMARK) return LCE_EARG;
    if (METHODS[m].dyn != P->dyn) return LCE_EARG;
    if (m == LCE_ROD_EXACT_CF && (P->clamp_end || r->p->gravity != 0.0)) return LCE_EARG;
    P->meth = &METHODS[m];
    r->method = P->meth->name;
    P->hi = m == LCE_ROD_EXACT_CF && r->nq == 2;
    if (P->hi) r->method = "quasi-static-exact-f0-order4";
    r->order_S = P->hi ? 4 : 2;
    P->lu_ok = 0;
    P->j_at_u = 0;
    return LCE_OK;
}

/* Element means of the section inputs: the midpoint value (nq = 1) or the 2-point Gauss
 * mean (nq = 2), what the linear-theta element takes (eqs. 10-11). */
static void element_means(const lce_rod *r, const double *ebq, const double *ksq, double *eb,
                          double *ks)
{
    const int nq = r->nq;
    for (int e = 0; e < r->n_s; e++) {
        double a = 0.0, b = 0.0;
        for (int q = 0; q < nq; q++) {
            a += ebq[nq * e + q];
            b += ksq[nq * e + q];
        }
        eb[e] = a / nq;
        ks[e] = b / nq;
    }
}

int lce_rod_step(lce_rod *r, double dt, const double *eps_bar, const double *kappa_s)
{
    rod_priv *P = r->priv;
    const int n = P->n, N = P->N, dyn = P->dyn;
    int rc, iters = 0;
    const double dts = dt / P->T0;
    if (dyn && !(dts > 0)) return LCE_EARG;  /* before any state change */
    memcpy(P->ebq, eps_bar, (size_t)(r->nq * n) * sizeof *eps_bar);
    memcpy(P->ksq, kappa_s, (size_t)(r->nq * n) * sizeof *kappa_s);
    element_means(r, eps_bar, kappa_s, P->eb_cur, P->ks_cur);
    const double *eb = P->eb_cur, *ks = P->ks_cur;
    if (P->need_init) {   /* N_0 = EA (eps - eps_bar) of the initial shape, eq. (10) */
        for (int e = 0; e < n; e++) {
            P->eb_acc[e] = eb[e];
            P->ks_acc[e] = ks[e];
            P->N_acc[e] = P->a * (axial_strain(P, P->u_acc, e) - eb[e]);
            P->Q_acc[e] = 0.0;
        }
        P->need_init = 0;
        P->fresh = 1;
    }
    P->r_at_u = 0;
    if (P->bad || P->fresh) {
        memcpy(P->u, P->u_acc, (size_t)N * sizeof *P->u);
        if (dyn)  /* predictor q_n + dt v_n (a_n rings in the stiff modes: left out) */
            for (int i = 0; i <= n; i++)
                for (int d = 0; d < 3; d++) P->u[5 * i + d] += dts * P->v_acc[3 * i + d];
        if (P->bad) P->lu_ok = 0;
        if (dyn) prep_step(P);
        if (P->meth->solve != solve_exact_cf && !P->bad) predict(P, dyn, dts, eb, ks);
    }
    P->dt_cur = dts;
    P->fresh = 0;
    r->load_substeps = 1;
    rc = P->meth->solve(r, P, dts, eb, ks, &iters);
    r->newton_iters = iters;
    r->newton_total += iters;
    P->bad = rc != LCE_OK;
    if (rc) return rc;
    if (dyn) finish_dynamic(P, dts, eb);
    publish(r, P, eb, ks);
    return LCE_OK;
}

void lce_rod_accept(lce_rod *r)
{
    rod_priv *P = r->priv;
    double *x = P->uh2;   /* history for predict(): u_acc -> uh1 -> uh2 */
    P->uh2 = P->uh1;
    P->uh1 = P->u_acc;
    P->u_acc = x;
    P->hh2 = P->hh1;
    P->hh1 = P->dt_cur;
    memcpy(P->u_acc, P->u, (size_t)P->N * sizeof *P->u);
    memcpy(P->v_acc, P->v, (size_t)(3 * (P->n + 1)) * sizeof *P->v);
    memcpy(P->a_acc, P->acc, (size_t)(3 * (P->n + 1)) * sizeof *P->acc);
    memcpy(P->eb_acc, P->eb_cur, (size_t)P->n * sizeof *P->eb_acc);
    memcpy(P->ks_acc, P->ks_cur, (size_t)P->n * sizeof *P->ks_acc);
    memcpy(P->N_acc, P->N_cur, (size_t)P->n * sizeof *P->N_acc);
    memcpy(P->Q_acc, P->Q_cur, (size_t)P->n * sizeof *P->Q_acc);
    memcpy(P->thq_acc, P->thq, (size_t)(r->nq * P->n) * sizeof *P->thq);
    P->fresh = 1;
}

void lce_rod_reject(lce_rod *r)
{
    rod_priv *P = r->priv;
    memcpy(P->u, P->u_acc, (size_t)P->N * sizeof *P->u);
    memcpy(P->v, P->v_acc, (size_t)(3 * (P->n + 1)) * sizeof *P->v);
    memcpy(P->acc, P->a_acc, (size_t)(3 * (P->n + 1)) * sizeof *P->acc);
    memcpy(P->eb_cur, P->eb_acc, (size_t)P->n * sizeof *P->eb_cur);
    memcpy(P->ks_cur, P->ks_acc, (size_t)P->n * sizeof *P->ks_cur);
    memcpy(P->N_cur, P->N_acc, (size_t)P->n * sizeof *P->N_cur);
    memcpy(P->Q_cur, P->Q_acc, (size_t)P->n * sizeof *P->Q_cur);
    memcpy(P->thq, P->thq_acc, (size_t)(r->nq * P->n) * sizeof *P->thq);
    P->fresh = 1;
    P->bad = 0;
    publish(r, P, P->eb_acc, P->ks_acc);
}

/* Shape inside element e at local coordinate xi in [0, 1], from the element's own
 * interpolation: theta linear and r' = lambda_e t(theta) (chord of the partial element),
 * or, for the 4th-order closed form, theta quadratic and r' = (1 + eps) t(theta) with the
 * 3-point Gauss rule on [0, xi] (xi = 1 reproduces node e + 1 exactly in both cases). */
void lce_rod_shape_at(const lce_rod *r, int e, double xi, double *x, double *y, double *th)
{
    const rod_priv *P = r->priv;
    const double ta = r->theta[e], ds = r->S[e + 1] - r->S[e];
    if (P->hi) {
        double dx, dy;
        cf4_partial(ds, P->ksq[2 * e], P->ksq[2 * e + 1], P->ebq[2 * e], P->ebq[2 * e + 1], ta, xi,
                    &dx, &dy, th);
        *x = r->x[e] + dx;
        *y = r->y[e] + dy;
        return;
    }
    const double d = 0.5 * xi * (r->theta[e + 1] - ta), sc = d * d < 1e-2 ? sinc_small(d) : sin(d) / d;
    const double l = r->stretch[e] * ds * xi * sc;
    if (xi >= 1.0) {   /* the node itself (the constraint holds to the solver tolerance) */
        *x = r->x[e + 1];
        *y = r->y[e + 1];
        *th = r->theta[e + 1];
        return;
    }
    *x = r->x[e] + l * cos(ta + d);
    *y = r->y[e] + l * sin(ta + d);
    *th = ta + 2.0 * d;
}

int lce_rod_n_unknowns(const lce_rod *r) { return ((const rod_priv *)r->priv)->N; }

void lce_rod_get_unknowns(const lce_rod *r, double *u)
{
    const rod_priv *P = r->priv;
    memcpy(u, P->u, (size_t)P->N * sizeof *u);
}

int lce_rod_eval(lce_rod *r, double dt, const double *eps_bar, const double *kappa_s,
                 const double *u, double *res, lce_band *jac)
{
    rod_priv *P = r->priv;
    double rn, dts = dt / P->T0;
    int dyn = P->dyn && dts > 0;
    if (dyn) prep_step(P);
    element_means(r, eps_bar, kappa_s, P->eb_sub, P->ks_sub);   /* scratch */
    return evaluate(P, u, dyn, dts, P->eb_sub, P->ks_sub, res, jac, &rn);
}
