/* rod_ga.c -- the time integrator of the dynamic rod (rod_ec.c): generalized-alpha of
 * Chung and Hulbert (J. Appl. Mech. 60, 1993) on the energy-conserving element, the
 * consistent initial acceleration it needs, the kinematics after a step and the step's
 * physical dissipation.
 *
 * For M a + C v + K q = F the scheme is M a_{n+1-am} + C v_{n+1-af} + K q_{n+1-af} = F
 * (x_{n+1-a} = (1 - a) x_{n+1} + a x_n) with Newmark's kinematics
 *   q_{n+1} = q_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}],
 *   v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}],
 * and from the spectral radius rho = rho_inf at infinite frequency
 *   am = (2 rho - 1)/(rho + 1), af = rho/(rho + 1), gamma = 1/2 - am + af,
 *   beta = (1 - am + af)^2/4:
 * second order, unconditionally stable, high frequencies damped to rho (rho = 1: none,
 * the average-acceleration trapezoid).  On the rod (rod_ec.c) the internal forces keep
 * the element's discrete gradients DD1, DD2 of the strain measures between q_n and
 * q_{n+1}; the force magnitudes that multiply them are taken at n+1-af: the bending
 * moment from (1 - af) kappa_{n+1} + af kappa_n (and kappa_s likewise), the elastic
 * axial force (1 - af) N_{n+1} + af N_n, the shear multiplier Q a free unknown with
 * D2(q_{n+1}) = 0.  The Kelvin-Voigt forces eta A deps/dt, eta I dkappa/dt use the strain
 * rates at n+1-af, the axial strain D1 carried as a coordinate with Newmark's kinematics
 * of its own (rate and acceleration per element), the curvature rate from the nodal
 * angular velocities; the viscous force c M v_{n+1-af}.  At rho = 1 this is the
 * energy-conserving step exactly (the rates are (D1(q_{n+1}) - D1(q_n))/dt and
 * (kappa_{n+1} - kappa_n)/dt), so that
 *   E_{n+1} - E_n = -(work of the light) - dt c |v_mid|_M^2
 *                   - sum_e dS [eta A dD1^2 + eta I dkappa^2]/dt
 * to the Newton tolerance; for rho < 1 the difference is the scheme's numerical
 * dissipation (W_num of the ledger, rod.c).  For a linear system the scheme is exactly
 * Chung-Hulbert's. */
#include <string.h>

#include "lce_error.h"
#include "rod_impl.h"

/* Coefficients for spectral radius rho in [0, 1] (rod_impl.h, rod_ga). */
void rod_ga_set(rod_ga *g, double rho)
{
    memset(g, 0, sizeof *g);
    g->rho = rho;
    g->am = (2.0 * rho - 1.0) / (rho + 1.0);
    g->af = rho / (rho + 1.0);
    g->gamma = 0.5 - g->am + g->af;
    g->beta = 0.25 * (1.0 - g->am + g->af) * (1.0 - g->am + g->af);
    const double b = g->beta, gm = g->gamma, am = g->am, af = g->af;
    g->aq = 1.0 / b;
    g->aa = -(0.5 - b) / b;
    g->cM = (1.0 - am) / b;
    g->ca = am + (1.0 - am) * g->aa;
    g->vq = gm / b;
    g->vv = 1.0 - gm / b;
    g->va = (1.0 - gm) - gm * (0.5 - b) / b;
    g->cv = (1.0 - af) * g->vq;
    g->kvv = 1.0 - g->cv;
    g->kva = (1.0 - af) * g->va;
    g->cf = 1.0 - af;
    g->cg = 0.5 - af;
    g->rf = af / (1.0 - af);
    g->cN = 1.0 / (1.0 - af);
    g->cN0 = af / (1.0 - af);
    /* local position error e = err dt^2 (a_{n+1} - a_n): Newmark's beta - 1/6, plus
     * (am - af)/2 because the scheme's a_n is the acceleration at t_n + (am - af) dt
     * (Zienkiewicz-Xie's estimate is for a_n = a(t_n); test_review measures it) */
    g->err = b - 1.0 / 6.0 + 0.5 * (am - af);
    g->uses_a = g->ca != 0.0 || g->kva != 0.0;

}

/* Newmark update of one coordinate over the step: increment dq from x_n with rate v,
 * acceleration a at n; new rate and acceleration into *v1, *a1. */
static inline void newmark(const rod_ga *g, double dt, double dq, double v, double a, double *v1,
                           double *a1)
{
    *a1 = g->aq * (dq - dt * v) / (dt * dt) + g->aa * a;
    *v1 = g->vq * dq / dt + g->vv * v + dt * g->va * a;
}

/* The time integrator's prediction of nodal coordinate j (0..3n+2, x y theta per node)
 * at the end of a step dt (scaled) from the accepted state, where its accelerations are
 * smooth (rho_inf < 1): Newmark's kinematics with a_{n+1} extrapolated linearly from
 * a_{n-1}, a_n, q_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}] (error O(dt^4)). */
static inline double predict_q(const rod_priv *P, double dt, int j)
{
    const rod_ga *g = &P->ga;
    const double ra = P->hh1 > 0 ? dt / P->hh1 : 0.0;
    const double a0 = P->an_acc[j], a1 = a0 + ra * (a0 - P->an_prev[j]);
    const int i = j / 3, d = j - 3 * i;
    return P->u_acc[5 * i + d] + dt * P->v_acc[j] + dt * dt * ((0.5 - g->beta) * a0 + g->beta * a1);
}

/* Newton's start for the step from the accepted state (P->u holds it; scaled dt).
 * rho_inf = 1: q_n + dt v_n (its a_n rings in the stiff modes).  Else predict_q and the
 * element forces extrapolated quadratically from the last three accepted steps
 * (linearly from two). */
void rod_ga_start(rod_priv *P, double dt)
{
    double *u = P->u;
    if (!P->ga.uses_a) {
        for (int i = 0; i <= P->n; i++)
            for (int d = 0; d < 3; d++) u[5 * i + d] += dt * P->v_acc[3 * i + d];
        return;
    }
    for (int i = 0; i <= P->n; i++)
        for (int d = 0; d < 3; d++) u[5 * i + d] = predict_q(P, dt, 3 * i + d);
    const double h1 = P->hh1, h2 = P->hh2;
    if (!(h1 > 0)) return;
    double l0 = 1.0 + dt / h1, l1 = -dt / h1, l2 = 0.0;
    if (h2 > 0) {
        l0 = (dt + h1) * (dt + h1 + h2) / (h1 * (h1 + h2));
        l1 = -dt * (dt + h1 + h2) / (h1 * h2);
        l2 = dt * (dt + h1) / ((h1 + h2) * h2);
    }
    for (int e = 0; e < P->n; e++)
        for (int d = 3; d < 5; d++) {
            const int k = 5 * e + d;
            u[k] = l0 * P->u_acc[k] + l1 * P->uh1[k] + (h2 > 0 ? l2 * P->uh2[k] : 0.0);
        }
}

/* The predicted nodal angles (predict_q) into up[5 i + 2]; 0 where the integrator has
 * no smooth accelerations (rho_inf = 1: nothing written). */
int rod_ga_predict_angles(const rod_priv *P, double dt, double *up)
{
    if (!P->ga.uses_a) return 0;
    for (int i = 0; i <= P->n; i++) up[5 * i + 2] = predict_q(P, dt, 3 * i + 2);
    return 1;
}

/* After a converged step (scaled dt; lam[e] = D1(q_{n+1})): nodal velocities and
 * Newmark accelerations, the reported acceleration a_{n+1-am} (at rho = 1 the step mean
 * (v_{n+1} - v_n)/dt), the elements' axial strain rates (with eta: they enter nothing
 * else), and the step's physical dissipation P->dWd (scaled): the viscous work
 * c v_{n+1-af} . M dq and the Kelvin-Voigt work sum dS (N_v dD1 + M_v dkappa), each from
 * its own expression. */
void rod_kinematics(rod_priv *P, double dt, const double *lam)
{
    const rod_ga *g = &P->ga;
    const double *u = P->u, *u0 = P->u_acc;
    double wc = 0.0, wkv = 0.0;
    for (int i = 0; i <= P->n; i++)
        for (int d = 0; d < 3; d++) {
            const int j = 3 * i + d;
            const double dq = u[5 * i + d] - u0[5 * i + d];
            newmark(g, dt, dq, P->v_acc[j], P->an_acc[j], &P->v[j], &P->an[j]);
            P->acc[j] = (1.0 - g->am) * P->an[j] + g->am * P->an_acc[j];
            if (d < 2 && P->c != 0.0) wc += P->m[i] * (g->cv * dq + P->dkv[j]) / dt * dq;
        }
    for (int e = 0; P->c != 0.0 && e < P->n; e++) {
        const double mo = rod_mass_off(P, e);
        for (int d = 0; d < 2; d++) {   /* off-diagonal part of the consistent mass */
            const int a = 5 * e + d, b = a + 5, ja = 3 * e + d, jb = ja + 3;
            const double qa = u[a] - u0[a], qb = u[b] - u0[b];
            const double za = (g->cv * qa + P->dkv[ja]) / dt, zb = (g->cv * qb + P->dkv[jb]) / dt;
            wc -= mo * (za - zb) * (qa - qb);
        }
    }
    for (int e = 0; P->zeta != 0.0 && e < P->n; e++) {
        const double ds = P->ds[e], lam0 = P->pre[PRE * e + 5], dD = lam[e] - lam0;
        const double dke = dt * (g->kvv * P->ed_acc[e] + dt * g->kva * P->edd_acc[e]);
        newmark(g, dt, dD, P->ed_acc[e], P->edd_acc[e], &P->ed[e], &P->edd[e]);
        const int ta = 5 * e + 2, tb = ta + 5;
        const double dth = u[tb] - u0[tb] - (u[ta] - u0[ta]);
        const double rk = (g->cv * dth + P->dkv[3 * e + 5] - P->dkv[3 * e + 2]) / (dt * ds);
        wkv += ds * (P->a * (g->cv * dD + dke) / dt * dD + rk * dth / ds);
    }
    P->dWd = P->c * wc + P->zeta * wkv;
}

/* The initial acceleration of a release from rest (v = 0) at the accepted state with
 * inputs eb, ks and forces N_acc, for the time integrator and step dt (scaled).  The
 * consistent one, M a + f_int(q_0) + m g e2 - F_tip = 0 on the constraint (grad D2 . a =
 * 0), is dominated by modes the step cannot resolve where the release is not smooth (the
 * arc's moment jumps to 0 at the free end: |a| ~ 1e3 times the first mode's at the tip),
 * and generalized-alpha then overshoots in the first steps (velocities ~ Omega times too
 * large for a mode with Omega = omega dt >> 1; measured on oscill: +40 % energy in three
 * steps, or no Newton convergence).  Instead a_0 = cM/dt^2 delta with delta the first
 * Newton update of the step from q_0 with a_n = 0, (cM/dt^2 M + K_step) delta = -R(q_0):
 * a_0 = -M^-1 f_int (1 + O((omega dt)^2)) for the resolved modes (second order kept: the
 * first step's position error is O(dt^4)), ~ -q/(dt^2) bounded for the stiff ones; on
 * the linearized constraint by construction.  Also the axial strain acceleration
 * edd = grad D1 . a_0.  The LU stays for the first step.  LCE_OK, LCE_ELAPACK, LCE_ENAN. */
int rod_init_accel(rod_priv *P, const double *eb, const double *ks, double dt)
{
    const int n = P->n, N = P->N;
    memset(P->an_acc, 0, (size_t)(3 * (n + 1)) * sizeof(double));
    memset(P->edd_acc, 0, (size_t)n * sizeof(double));
    rod_prep_step(P, dt);
    double rn, *b = P->du;
    int rc = rod_assemble_ec(P, P->u_acc, dt, eb, ks, b, P->J, &rn);
    if (rc) return rc;
    for (int j = 0; j < N; j++) b[j] = -b[j];
    P->j_at_u = 0;
    P->lu_ok = 0;
    if (lce_band_factor(P->J) != 0 || lce_band_solve(P->J, b, 1, N) != 0) return LCE_ELAPACK;
    P->lu_ok = 1;   /* a good start for the first step's Newton (same mode and dt) */
    P->lu_dyn = 1;
    P->lu_dt = dt;
    const double c2 = P->ga.cM / (dt * dt), *u = P->u_acc;
    for (int i = 0; i <= n; i++)
        for (int d = 0; d < 3; d++) P->an_acc[3 * i + d] = c2 * b[5 * i + d];
    for (int e = 0; e < n; e++) {   /* edd = grad D1 . a, D1 = dr . h t / dS */
        const int ra = 5 * e, rb = ra + 5, ta = ra + 2, tb = rb + 2;
        const double tm = 0.5 * (u[ta] + u[tb]), dd = 0.5 * (u[tb] - u[ta]), ds = P->ds[e];
        double h, h1, h2;
        rod_hinv(dd, &h, &h1, &h2);
        const double t[2] = {cos(tm), sin(tm)}, nn[2] = {-t[1], t[0]};
        const double dr[2] = {u[rb] - u[ra], u[rb + 1] - u[ra + 1]};
        double s = 0.0;
        for (int j = 0; j < 2; j++) {
            s += (b[rb + j] - b[ra + j]) * h * t[j];
            s += dr[j] * (0.5 * (h * nn[j] - h1 * t[j]) * b[ta] + 0.5 * (h * nn[j] + h1 * t[j]) * b[tb]);
        }
        P->edd_acc[e] = c2 * s / ds;
    }
    for (int j = 0; j < 3 * (n + 1); j++)
        if (!isfinite(P->an_acc[j])) return LCE_ENAN;
    return LCE_OK;
}
