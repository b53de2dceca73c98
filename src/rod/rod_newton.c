/* rod_newton.c -- Newton for the rod's step equations (rod_static.c, rod_ec.c), shared by
 * the quasi-static and the dynamic methods, and the predictor of its start.
 *
 * Start from the last iterate (first call of a step: the accepted state, or q_n + dt v_n
 * when dynamic, replaced by the extrapolation of the last accepted iterates when that has
 * the smaller residual, see rod_predict), backtracking line search on the scaled residual
 * norm, stop when the scaled update is <= TOL_DU (quadratic convergence then leaves
 * ~1e-20) or the residual is at round-off.  Modified Newton: the band LU is kept across
 * iterations, split calls and steps (same mode and dt) while the full step it gives
 * contracts by <= RHO_REUSE; else the Jacobian is refactored at the current iterate
 * (r->true_newton forces a refactor at every iterate).  Dynamic: when the factors of an
 * earlier step fail that test, the next REUSE_SKIP steps start with a fresh LU at
 * Newton's start (the try costs a solve and two residuals and, on the moving beam of
 * oscill, fails in 86 % of the steps: 9.21 -> 8.25 G instructions). */
#include <string.h>

#include "lce_error.h"
#include "rod_impl.h"

#define MAXIT 40          /* Newton iterations per solve */
#define MAXLS 12          /* line-search halvings */
#define TOL_DU 1e-10      /* scaled update */
#define TOL_R 1e-14       /* scaled residual: already at round-off */
#ifndef RHO_REUSE
#define RHO_REUSE 0.03    /* modified Newton: refactor above this contraction ratio
                           * (measured best of 0.03/0.1/0.2 on slowly varying inputs) */
#endif
#ifndef REUSE_SKIP
#define REUSE_SKIP 8      /* dynamic: steps that start with a fresh LU after the factors
                           * of an earlier step failed to contract (oscill at rho_inf =
                           * 0.75: they do in 14 % of the steps, and a failed try costs
                           * a band solve and two residuals) */
#endif

/* The step equations in force: the Newmark step (dyn) or equilibrium. */
int rod_evaluate(rod_priv *P, const double *u, int dyn, double dt, const double *eb,
                 const double *ks, double *R, lce_band *J, double *rn)
{
    return dyn ? rod_assemble_ec(P, u, dt, eb, ks, R, J, rn) : rod_assemble(P, u, eb, ks, R, J, rn);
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
        int rc = rod_evaluate(P, P->u, dyn, dt, eb, ks, P->R, P->J, rn);
        if (rc) return rc;
    }
    P->j_at_u = 0;
    P->lu_ok = 0;
    P->lu_old = 0;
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
int rod_newton(lce_rod *r, rod_priv *P, int dyn, double dt, const double *eb, const double *ks,
               int *iters)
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
        rc = rod_evaluate(P, P->u, dyn, dt, eb, ks, P->R, want_j ? P->J : NULL, &rn);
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
        if (!fresh && dyn && !r->true_newton && dn <= TOL_DU && dn_prev > 0 &&
            dn <= RHO_REUSE * dn_prev) {
            /* the last update of a solve that contracts: taken without its residual
             * (the stopping test is on the update; the residual reported is the one
             * before it) -- one residual less per dynamic step */
            for (int i = 0; i < P->N; i++) P->u[i] += P->du[i];
            r->residual = rn;
            return LCE_OK;
        }
        if (!fresh) {   /* reused factors: full step, kept only if it contracts */
            for (int i = 0; i < P->N; i++) P->ut[i] = P->u[i] + P->du[i];
            rc = rod_evaluate(P, P->ut, dyn, dt, eb, ks, P->R, NULL, &rt);
            double rho = dn_prev > 0 ? dn / dn_prev : rt / rn;
            if (rc == LCE_OK && ((rho <= RHO_REUSE && rt <= (1.0 - 1e-4) * rn) ||
                                 rt <= TOL_R || (dn <= TOL_DU && rt <= 10.0 * rn)))
                ok = 1;
            else {   /* refactor at the current iterate (R is recomputed there) */
                if (P->lu_old) P->lu_skip = REUSE_SKIP;
                P->lu_ok = 0;
                dn_prev = -1.0;
                continue;
            }
        } else {
            /* J is assembled at the trial points only when it will be factored next */
            lce_band *Jt = r->true_newton ? P->J : NULL;
            for (int ls = 0; ls <= MAXLS; ls++) {
                for (int i = 0; i < P->N; i++) P->ut[i] = P->u[i] + alpha * P->du[i];
                rc = rod_evaluate(P, P->ut, dyn, dt, eb, ks, P->R, Jt, &rt);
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
void rod_predict(rod_priv *P, int dyn, double dts, const double *eb, const double *ks)
{
    const double h1 = P->hh1, h2 = P->hh2, t = dts;
    if (!(h1 > 0 && t > 0) || (!dyn && !(h2 > 0))) return;
    if (dyn && P->ga.uses_a) return;   /* the Newmark start with a_n is better (rod_ga) */
    double l0 = 1.0 + t / h1, l1 = -t / h1, l2 = 0.0;
    if (!dyn) {
        l0 = (t + h1) * (t + h1 + h2) / (h1 * (h1 + h2));
        l1 = -t * (t + h1 + h2) / (h1 * h2);
        l2 = t * (t + h1) / ((h1 + h2) * h2);
    }
    double r0, r1;
    if (rod_evaluate(P, P->u, dyn, dts, eb, ks, P->R, NULL, &r0) != LCE_OK) return;
    if (dyn) {
        memcpy(P->ut, P->u, (size_t)P->N * sizeof *P->ut);
        for (int i = 2; i < P->N; i += 5) P->ut[i] = l0 * P->u_acc[i] + l1 * P->uh1[i];
    } else
        for (int i = 0; i < P->N; i++)
            P->ut[i] = l0 * P->u_acc[i] + l1 * P->uh1[i] + l2 * P->uh2[i];
    if (rod_evaluate(P, P->ut, dyn, dts, eb, ks, P->du, NULL, &r1) == LCE_OK && r1 < r0) {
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

