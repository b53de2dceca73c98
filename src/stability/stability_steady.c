/* stability_steady.c -- the steady lit equilibrium: the fixed point of the time step
 * (stability.h), found as a zero of G(theta) = Phi(theta) - theta on the section angles.
 *
 * Phi: the light at the sections for angles theta (eqs. 14-15), the steady n_c of every
 * column marched from the lit face (photochem.h lce_photo_column_steady: each layer's
 * scalar equation to round-off), its heat source (eq. 4), the steady T (K theta_T =
 * bw .* H with the heat stage's operator), the strain moments (lce_photo_strain), and
 * the rod's static equilibrium for them (quasi-static Newton, method STATIC: the
 * element the Newmark step uses) -- whose section angles are Phi(theta).  All but the
 * rod are explicit per section, so
 *   dPhi/dtheta = W (-K^{-1} D) ds/dtheta,   ds_i/dtheta_i from
 *   dn = -P_n^{-1} P_J dJ (P_n lower triangular from the lit face), dT = K_h^{-1} bw .* dH,
 * with the rod's static Jacobian K and input derivatives D (rod.h lce_rod_linearize) and
 * W the sections' interpolation of the nodal angles: Newton on theta with a backtracking
 * line search.  Where it fails from the start given: continuation in Jbar (2, 4, ..., 64
 * equal steps from the dark beam), then a time march of the split (the scene itself,
 * damping and all) whose mean angles over its last second Newton starts from. */
#include "stability_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lce_alloc.h"
#include "light.h"
#include "photochem.h"
#include "split.h"

#define NEWTON_MAX 40
#define NEWTON_TOL 1e-12      /* max |G| [rad] */
#define LS_MAX 12
#define CONT_MAX 64
#define GRAZE_NEWTON 1e-4     /* Newton failing this close to grazing: the kink's fault */
#define MARCH_MAX 100.0       /* the longest time march [s] ... */
#define MARCH_STEPS 2e5       /* ... and at most this many steps */

/* The fields of the steady state for section angles th and light jbar. */
static int fields(lce_stab *st, const double *th, double jbar)
{
    const lce_params *p = st->p;
    const int nz = st->n_z, ncs = st->n_cs;
    lce_light_surface(p, jbar, ncs, st->lit, th, st->Js, st->face);
    /* inside the grazing band the light is taken as none (at most GRAZE Jbar: cos(pi/2)
     * is 6e-17, not 0, in floating point); the straight beam along the light is then
     * exactly its equilibrium, which lce_stab_linearize treats by the odd part */
    for (int i = 0; i < ncs; i++)
        if (fabs(cos(th[i] + p->alpha)) < GRAZE) st->Js[i] = 0.0;
    double *H = st->work;   /* [ncs nz] */
    for (int i = 0; i < ncs; i++) {
        double *n = st->nc + (size_t)i * nz;
        if (lce_photo_column_steady(p, nz, st->face[i], st->Js[i], n) != LCE_OK) return LCE_EARG;
        lce_photo_column(p, nz, st->face[i], st->Js[i], n, NULL, H + (size_t)i * nz, NULL, NULL,
                         NULL, NULL);
    }
    if (st->use_heat) {
        const size_t ncz = (size_t)ncs * nz;
        if (p->h_c > 0.0) {
            for (size_t k = 0; k < ncz; k++) st->T[k] = st->hbw[k % (size_t)nz] * H[k];
            if (lce_sptri_solve(st->hK, st->T, ncs, nz) != 0) return LCE_ELAPACK;
            for (size_t k = 0; k < ncz; k++) st->T[k] += p->T_env;
        } else {
            for (size_t k = 0; k < ncz; k++) st->T[k] = p->T_0;   /* dark, insulated */
        }
    }
    lce_photo_strain(p, ncs, nz, st->nc, st->use_heat ? st->T : NULL, st->eb, st->ks);
    for (int i = 0; i < ncs; i++)
        if (!isfinite(st->eb[i]) || !isfinite(st->ks[i])) return LCE_ENAN;
    return LCE_OK;
}

int stab_fields(lce_stab *st, const double *th) { return fields(st, th, st->p->J); }

/* Phi(th) into out; the rod's equilibrium (accepted: the next solve starts there). */
static int phi_map(lce_stab *st, const double *th, double jbar, double *out)
{
    int rc = fields(st, th, jbar);
    if (rc != LCE_OK) return rc;
    rc = lce_rod_step(st->rod, 0.0, st->eb, st->ks);
    if (rc != LCE_OK) {
        lce_rod_reject(st->rod);
        return rc;
    }
    lce_rod_accept(st->rod);
    memcpy(out, st->rod->theta_q, (size_t)st->n_cs * sizeof *out);
    return LCE_OK;
}

static double max_abs_diff(const double *a, const double *b, int n)
{
    double r = 0.0;
    for (int i = 0; i < n; i++) r = fmax(r, fabs(a[i] - b[i]));
    return r;
}

/* ds_i/dtheta_i (eb, ks per section) at the current fields, into dse, dsk [ncs]. */
static void strain_by_angle(lce_stab *st, double jbar, const double *th, double *dse, double *dsk)
{
    const lce_params *p = st->p;
    const int nz = st->n_z;
    double *Pn = st->Pn, *PJ = st->PJ, *Hn = st->Hn, *HJ = st->HJ, *dn = st->work, *dT = dn + nz;
    for (int i = 0; i < st->n_cs; i++) {
        const double c = cos(th[i] + p->alpha);
        const double dJ = -st->lit[i] * jbar * (c >= 0.0 ? 1.0 : -1.0) * sin(th[i] + p->alpha);
        const double *n = st->nc + (size_t)i * nz;
        lce_photo_column(p, nz, st->face[i], st->Js[i], n, NULL, NULL, Pn, PJ, Hn, HJ);
        /* P_n dn = -P_J dJ, forward from the lit face (P_n lower triangular there) */
        const int j0 = st->face[i] > 0 ? nz - 1 : 0, dj = st->face[i] > 0 ? -1 : 1;
        for (int k = 0, j = j0; k < nz; k++, j += dj) {
            double b = -PJ[j] * dJ;
            for (int m = 0, l = j0; m < k; m++, l += dj) b -= Pn[j + (size_t)nz * l] * dn[l];
            dn[j] = b / Pn[j + (size_t)nz * j];
        }
        dse[i] = dsk[i] = 0.0;
        for (int j = 0; j < nz; j++) {
            dse[i] += st->sne[j] * dn[j];
            dsk[i] += st->snk[j] * dn[j];
        }
        if (!st->use_heat || !(p->h_c > 0.0)) continue;
        for (int j = 0; j < nz; j++) {
            double h = HJ[j] * dJ;
            for (int l = 0; l < nz; l++) h += Hn[j + (size_t)nz * l] * dn[l];
            dT[j] = st->hbw[j] * h;
        }
        lce_sptri_solve(st->hK, dT, 1, nz);
        for (int j = 0; j < nz; j++) {
            dse[i] += st->ste[j] * dT[j];
            dsk[i] += st->stk[j] * dT[j];
        }
    }
}

/* The Newton matrix dPhi/dtheta - I (ncs x ncs, column-major) at the rod's state. */
static int newton_matrix(lce_stab *st, double jbar, const double *th, double *Jm)
{
    const int N = st->N, ncs = st->n_cs, nq = st->nq;
    double *dse = st->work + 2 * (size_t)st->n_z, *dsk = dse + ncs;
    strain_by_angle(st, jbar, th, dse, dsk);
    lce_rod_get_unknowns(st->rod, st->u);
    int rc = lce_rod_linearize(st->rod, st->eb, st->ks, st->u, st->K, NULL, NULL, st->D, NULL);
    if (rc != LCE_OK) return rc;
    /* columns du/dtheta_i = -K^{-1} (D_eb,i dse_i + D_ks,i dsk_i) */
    double *U = st->work2;
    for (int i = 0; i < ncs; i++)
        for (int r = 0; r < N; r++)
            U[r + (size_t)N * i] = -(st->D[r + (size_t)N * i] * dse[i] +
                                     st->D[r + (size_t)N * (ncs + i)] * dsk[i]);
    double *Kc = st->work2 + (size_t)N * ncs;
    memcpy(Kc, st->K, (size_t)N * N * sizeof *Kc);
    if (lce_dense_lu_solve(st->dn, N, Kc, U, ncs) != 0) return LCE_ELAPACK;
    for (int i = 0; i < ncs; i++)
        for (int k = 0; k < ncs; k++) {
            const int e = k / nq;
            const double x = st->xi[k % nq];
            const double v = (1.0 - x) * U[5 * e + 2 + (size_t)N * i] + x * U[5 * e + 7 + (size_t)N * i];
            Jm[k + (size_t)ncs * i] = v - (k == i ? 1.0 : 0.0);
        }
    return LCE_OK;
}

/* Newton on G(theta) = Phi(theta) - theta from th (updated in place). */
static int newton(lce_stab *st, double jbar, double *th, int *iters, double *res)
{
    const int ncs = st->n_cs;
    double *ph = st->Afull, *trial = ph + ncs, *ph2 = trial + ncs, *dth = ph2 + ncs;
    double *Jm = dth + ncs;   /* Afull is free until the linearization */
    int rc = phi_map(st, th, jbar, ph);
    if (rc != LCE_OK) return rc;
    double r = max_abs_diff(ph, th, ncs);
    for (int it = 0; it < NEWTON_MAX; it++) {
        *res = r;
        if (r <= NEWTON_TOL) return LCE_OK;
        if ((rc = newton_matrix(st, jbar, th, Jm)) != LCE_OK) return rc;
        for (int i = 0; i < ncs; i++) dth[i] = th[i] - ph[i];
        if (lce_dense_lu_solve(st->dn, ncs, Jm, dth, 1) != 0) return LCE_ELAPACK;
        (*iters)++;
        double lam = 1.0, rn = INFINITY;
        for (int ls = 0; ls < LS_MAX; ls++, lam *= 0.5) {
            for (int i = 0; i < ncs; i++) trial[i] = th[i] + lam * dth[i];
            if (phi_map(st, trial, jbar, ph2) == LCE_OK) {
                rn = max_abs_diff(ph2, trial, ncs);
                if (rn < (1.0 - 0.25 * lam) * r || rn <= NEWTON_TOL) break;
            }
        }
        if (!(rn < r)) return LCE_ENEWTON;
        memcpy(th, trial, (size_t)ncs * sizeof *th);
        memcpy(ph, ph2, (size_t)ncs * sizeof *ph);
        r = rn;
    }
    *res = r;
    return r <= NEWTON_TOL ? LCE_OK : LCE_ENEWTON;
}

/* Continuation in Jbar: k/K Jbar, k = 1..K, each from the last, from the straight beam. */
static int continuation(lce_stab *st, double *th, int *iters, double *res, int *steps)
{
    for (int K = 2; K <= CONT_MAX; K *= 2) {
        memset(th, 0, (size_t)st->n_cs * sizeof *th);
        int rc = LCE_OK;
        for (int k = 1; k <= K && rc == LCE_OK; k++) rc = newton(st, st->p->J * k / K, th, iters, res);
        if (rc == LCE_OK) {
            *steps = K;
            return LCE_OK;
        }
    }
    return LCE_ENEWTON;
}

/* The split marched from the scene's initial state, the section angles averaged over
 * each second, until two successive means differ by less than 1e-4 rad (or t_max): a
 * start for Newton, also near an unstable equilibrium the run swings about.  At most
 * MARCH_MAX seconds and MARCH_STEPS steps (~20 s of CPU at oscill's size). */
static int march(lce_stab *st, double *th, double *t_marched)
{
    const lce_params *p = st->p;
    const int ncs = st->n_cs;
    int rc = LCE_OK;
    /* on the analysis' own discretization (the arrays here are sized by it): tol off */
    lce_params q = *p;
    q.tol = 0.0;
    lce_split *sp = lce_split_alloc(&q, &rc);
    if (!sp) return rc;
    /* long enough for the slowest decay the scene names (tau, 1/c), never beyond
     * MARCH_MAX seconds or MARCH_STEPS steps */
    const double dt = p->dt;
    const double t_max = fmin(fmin(10.0 + 5.0 * p->tau + 5.0 / fmax(p->damping, 0.1), MARCH_MAX),
                              MARCH_STEPS * dt);
    double *mean = st->work2, *last = mean + ncs;
    int restart = 1, n = 0, have_last = 0;
    long k = 0;
    memset(mean, 0, (size_t)ncs * sizeof *mean);
    double t_chk = 1.0;
    while (lce_split_time(sp) < t_max) {
        if ((rc = lce_split_step(sp, dt, restart)) != LCE_OK) break;
        lce_split_accept(sp, dt);
        restart = 0;
        const double *thq = lce_split_section_theta(sp, &n);
        for (int i = 0; i < ncs; i++) mean[i] += thq[i];
        k++;
        if (lce_split_time(sp) < t_chk) continue;
        for (int i = 0; i < ncs; i++) mean[i] /= (double)k;
        const double ch = have_last ? max_abs_diff(mean, last, ncs) : INFINITY;
        memcpy(last, mean, (size_t)ncs * sizeof *last);
        memset(mean, 0, (size_t)ncs * sizeof *mean);
        have_last = 1;
        k = 0;
        t_chk += 1.0;
        if (ch < 1e-4) break;
    }
    memcpy(th, last, (size_t)ncs * sizeof *th);
    *t_marched = lce_split_time(sp);
    lce_split_free(sp);
    return have_last ? rc : LCE_ENEWTON;
}

/* The smallest |cos(theta + alpha)| over the lit sections (1 when dark). */
static double graze_min(const lce_stab *st, const double *th)
{
    double g = 1.0;
    for (int i = 0; i < st->n_cs; i++)
        if (st->lit[i] > 0.0 && st->p->J > 0.0) g = fmin(g, fabs(cos(th[i] + st->p->alpha)));
    return g;
}

/* After the solve: the tip, the smallest angle to grazing. */
static void finish_info(lce_stab *st)
{
    const lce_rod *r = st->rod;
    const int n = st->n_s;
    st->info.tip_x = r->x[n];
    st->info.tip_y = r->y[n];
    st->info.tip_theta = r->theta[n];
    st->info.graze = graze_min(st, st->th);
    lce_rod_get_unknowns(st->rod, st->u);
}

int lce_stab_steady(lce_stab *st, const double *theta0, char *err, size_t errlen)
{
    const int ncs = st->n_cs;
    lce_stab_info *in = &st->info;
    double *th = st->th;
    in->steady_iters = 0;
    in->steady_substeps = 1;
    in->steady_t_march = 0.0;
    st->have_steady = 0;
    if (theta0) memcpy(th, theta0, (size_t)ncs * sizeof *th);
    else memset(th, 0, (size_t)ncs * sizeof *th);
    int rc = LCE_ENEWTON;
    in->steady_method = LCE_STEADY_NEWTON;
    if (st->steady_from <= LCE_STEADY_NEWTON)
        rc = newton(st, st->p->J, th, &in->steady_iters, &in->steady_residual);
    if (rc != LCE_OK && st->steady_from <= LCE_STEADY_CONTINUATION) {
        in->steady_method = LCE_STEADY_CONTINUATION;
        rc = continuation(st, th, &in->steady_iters, &in->steady_residual, &in->steady_substeps);
    }
    if (rc != LCE_OK && graze_min(st, th) < GRAZE_NEWTON) {
        /* Newton fails on the kink of J |cos(theta + alpha)|: the iterates end at grazing
         * incidence, where no linearization applies either (and a march would end there) */
        char why[512];
        snprintf(why, sizeof why, "stability: the steady iteration ends where the light grazes the "
                 "beam (|cos(theta + alpha)| = %.2g at a lit section): J |cos(theta + alpha)| is not "
                 "differentiable there, no linearization applies; choose alpha away from pi/2 - theta "
                 "(light along the straight beam: alpha = pi/2, or within 5e-05 of it, taken as pi/2)",
                 graze_min(st, th));
        return lce_params_key_error(st->p, "alpha", err, errlen, why);
    }
    if (rc != LCE_OK) {
        in->steady_method = LCE_STEADY_MARCH;
        in->steady_substeps = 1;
        rc = march(st, th, &in->steady_t_march);
        if (rc == LCE_OK) rc = newton(st, st->p->J, th, &in->steady_iters, &in->steady_residual);
    }
    if (rc != LCE_OK) {
        snprintf(err, errlen, "stability: no steady state found: Newton on the section angles "
                 "failed from %s, with continuation in J up to %d steps and after a time march "
                 "of %.3g s (residual %.3g rad)", theta0 ? "the given start" : "the straight beam",
                 CONT_MAX, in->steady_t_march, in->steady_residual);
        return LCE_ENEWTON;
    }
    /* the fields of the converged angles (the last phi_map may have been a trial) */
    if ((rc = phi_map(st, th, st->p->J, st->work2)) != LCE_OK) return rc;
    in->steady_residual = max_abs_diff(st->work2, th, ncs);
    finish_info(st);
    st->have_steady = 1;
    return LCE_OK;
}
