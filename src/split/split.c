/* split.c -- staggered coupling of light/photochemistry, heat and rod; the time loop.
 *
 * Cross-sections: quad_s per element, the midpoint or the two Gauss points (the rod takes
 * the spontaneous strains there, eqs. 10-11, and returns the angle there), plus one probe
 * section at probe_S for the history.
 * Step [t, t+dt], iteration k:
 *   theta1 (guess: extrapolated)  -> light: Jsurf at t and t+dt (eqs. 14-15)
 *   photochemistry (eqs. 2, 4, 5) -> n_c(t+dt), H averaged over the step
 *   heat (eqs. 3, 12, 13)         -> T(t+dt)
 *   strain moments (eqs. 1, 10, 11) -> rod (eqs. 6-9) -> theta(t+dt), kappa, lambda
 * until max|d kappa| / max(max|kappa|, 1/L) and max|d lambda| fall below split_tol, or
 * the angle fed to the light equals the angle the rod returns to split_tol.
 * Error estimate (adapt = on): the trapezoid-type local error h^3/12 y''' of the strain
 * moments, y''' from the third divided difference over the last accepted steps; in
 * dynamics also (beta - 1/6 + (am - af)/2) h^2 |a_{n+1} - a_n| (Zienkiewicz-Xie's, for
 * generalized-alpha's shifted a_n: rod.h err_coef) with accelerations a_{n+1-am}.
 * The summary lines of a run and the advice for a failed one: split_summary.c.
 */
#include "split_impl.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lce_alloc.h"
#include "lce_assert.h"
#include "light.h"
#include "mesh.h"
#include "checkpoint.h"
#include "output.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- life cycle --------------------------------------------------------------- */

void lce_split_free(lce_split *s)
{
    if (!s) return;
    lce_photo_free(s->ph);
    lce_heat_free(s->ht);
    lce_split_shade_free(s);
    lce_rod_free(s->rod);
    lce_free(s->S); lce_free(s->S_cs); lce_free(s->lit);
    lce_free(s->theta0); lce_free(s->theta1); lce_free(s->th_new); lce_free(s->Js0); lce_free(s->Js1);
    lce_free(s->face0); lce_free(s->face1);
    lce_free(s->eps_cs); lce_free(s->kap_cs);
    lce_free(s->lam_it); lce_free(s->kap_it); lce_free(s->kin_prev); lce_free(s->ein_prev); lce_free(s->theta_prev);
    lce_free(s->y_new); lce_free(s->y_hist); lce_free(s->a_old);
    lce_split_window_free(s);
    lce_split_decay_free(s);
    for (int i = 0; i < 3; i++) lce_table_close(&s->run_tab[i]);   /* a run freed while paused */
    lce_free(s);
}

/* theta at the cross-sections: the rod's (rod.h), the probe section's too, by the
 * element's own interpolation (linear, or quadratic under the order-4 closed form). */
static void theta_sections(const lce_split *s, double *th)
{
    memcpy(th, s->rod->theta_q, (size_t)s->n_cs * sizeof *th);
    th[s->n_cs] = lce_rod_theta_at(s->rod, s->probe_e, s->probe_xi);
}

/* The arrays of the coupling, sized by the rod's cross-sections (s->nq per element). */
static int alloc_arrays(lce_split *s)
{
    const size_t n = (size_t)s->n_s, na = (size_t)s->n_all, ncs = (size_t)s->n_cs;
    double **sec[] = {&s->S_cs, &s->lit, &s->theta0, &s->theta1, &s->th_new, &s->Js0, &s->Js1,
                      &s->eps_cs, &s->kap_cs, &s->theta_prev};
    int ok = 1;
    for (size_t k = 0; k < sizeof sec / sizeof *sec; k++) ok &= (*sec[k] = lce_calloc(na, sizeof(double))) != NULL;
    ok &= (s->face0 = lce_calloc(na, 1)) != NULL;
    ok &= (s->face1 = lce_calloc(na, 1)) != NULL;
    ok &= (s->lam_it = lce_calloc(n, sizeof(double))) != NULL;
    ok &= (s->kap_it = lce_calloc(n, sizeof(double))) != NULL;
    ok &= (s->kin_prev = lce_calloc(ncs, sizeof(double))) != NULL;
    ok &= (s->ein_prev = lce_calloc(ncs, sizeof(double))) != NULL;
    ok &= (s->y_new = lce_calloc((size_t)s->ny, sizeof(double))) != NULL;
    ok &= (s->y_hist = lce_calloc(3 * (size_t)s->ny, sizeof(double))) != NULL;
    ok &= (s->a_old = lce_calloc(2 * (n + 1), sizeof(double))) != NULL;
    return ok;
}

/* Where the cross-sections sit (the rod's xi in each element, then the probe at probe_S)
 * and the lit share of each: 1 or 0 unless the mesh is too coarse to put nodes on both
 * lit edges. */
static void place_sections(lce_split *s)
{
    const lce_params *p = s->p;
    const int n = s->n_s, nq = s->nq;
    for (int e = 0; e < n; e++)
        for (int q = 0; q < nq; q++)
            s->S_cs[nq * e + q] = s->S[e] + s->rod->xi[q] * (s->S[e + 1] - s->S[e]);
    double sp = p->probe_S * p->L;
    int pe = 0;
    while (pe < n - 1 && s->S[pe + 1] < sp) pe++;
    s->probe_e = pe;
    s->probe_xi = (sp - s->S[pe]) / (s->S[pe + 1] - s->S[pe]);
    if (s->probe_xi < 0) s->probe_xi = 0;
    if (s->probe_xi > 1) s->probe_xi = 1;
    s->S_cs[s->n_cs] = sp;
    LCE_ASSERT(s->probe_e >= 0 && s->probe_e < n);
    for (int e = 0; e < n; e++)
        for (int q = 0; q < nq; q++) {
            double h = s->S[e + 1] - s->S[e];
            double a = s->S[e] + h * q / nq, b = s->S[e] + h * (q + 1) / nq;
            s->lit[nq * e + q] = lce_light_lit_fraction(p, a, b);
        }
    s->lit[s->n_cs] = lce_light_lit_fraction(p, sp, sp);
}

lce_split *lce_split_alloc(const lce_params *p, int *rc)
{
    int why = LCE_ENOMEM;
    if (rc) *rc = why;
    lce_split *s = lce_calloc(1, sizeof *s);
    if (!s) return NULL;
    lce_warn_init(&s->warn);
    if (lce_split_choose(p, &s->pc, &s->warn, s->chosen, sizeof s->chosen) != LCE_OK) {
        lce_free(s);
        return NULL;
    }
    /* tol lowered a quasi-static run's dt for the cis kinetics: the ceiling may grow back
     * to the scene's dt as the kinetics slow (lce_split_dt_follow) */
    s->dt_cap = (!p->inertia && p->adapt && s->pc.dt < p->dt) ? p->dt : 0.0;
    s->p = p = &s->pc;
    lce_params_warnings(p, &s->warn);
    const int n = s->n_s = p->n_s;
    s->n_z = p->n_z;
    s->use_heat = p->effects != LCE_FX_CHEMICAL;
    if (!(s->S = lce_calloc((size_t)n + 1, sizeof(double)))) goto fail;
    if (lce_mesh_build(p, s->S) != LCE_OK) {
        why = LCE_EARG;
        goto fail;
    }
    for (int e = 0; e < n; e++) LCE_ASSERT(s->S[e + 1] > s->S[e]);   /* mesh.h: increasing */
    LCE_ASSERT(s->S[0] == 0.0 && s->S[n] == p->L);
    /* the rod says how many cross-sections an element has and where (rod->nq, rod->xi) */
    if (!(s->rod = lce_rod_alloc(p, s->S, n, &why))) goto fail;
    why = LCE_ENOMEM;   /* what alloc_arrays failing means */
    s->nq = s->rod->nq;
    s->n_cs = s->nq * n;
    s->n_all = s->n_cs + 1;
    s->ny = 2 * s->n_cs;
    if (!alloc_arrays(s)) goto fail;
    place_sections(s);
    if (!(s->ph = lce_photo_alloc(p, s->n_all, &why))) goto fail;
    /* effects = chemical: no heat stage, exactly -- T enters the model only through eq. (1) */
    if (s->use_heat && !(s->ht = lce_heat_alloc(p, s->n_all, &why))) goto fail;
    if (s->ht) lce_heat_warnings(s->ht, &s->warn);
    if (s->ht) lce_heat_set_substep(s->ht, lce_split_heat_xsub(p));
    lce_photo_warnings(p, &s->warn);
    if (p->shadow && (why = lce_split_shade_alloc(s)) != LCE_OK) goto fail;
    if ((why = lce_split_window_alloc(s)) != LCE_OK) goto fail;
    if ((why = lce_split_decay_alloc(s)) != LCE_OK) goto fail;
    why = LCE_ENOMEM;
    theta_sections(s, s->theta0);
    for (int e = 0; e < n; e++) {
        s->lam_it[e] = s->rod->stretch[e];
        s->kap_it[e] = s->rod->kappa[e];
    }
    s->st.dt_min_used = INFINITY;
    s->ctl.ckpt_every = 1.0;
    if (rc) *rc = LCE_OK;
    return s;
fail:
    lce_split_free(s);
    if (rc) *rc = why;
    return NULL;
}

/* ---- the staggered step ------------------------------------------------------- */

static int all_finite(const double *a, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(a[i])) return 0;
    return 1;
}

static int fail_at(lce_split *s, const char *stage, double dt, double res, int rc)
{
    s->fail_stage = stage;
    s->fail_t = s->t + dt;
    s->fail_res = res;
    lce_rod_reject(s->rod);
    return rc;
}

int lce_split_step(lce_split *s, double dt, int restart)
{
    const lce_params *p = s->p;
    const int n = s->n_s, na = s->n_all, nz = s->n_z, ncs = s->n_cs;
    const double jbar = lce_light_jbar(p, s->t + 0.5 * dt);
    double t0;
    /* shadow = on: the lit share of each section also excludes its shadowed part */
    const int shade = s->shd && jbar > 0.0;
    const double *lit1 = s->lit;
    lce_light_surface(p, jbar, na, shade ? lce_split_shade_start(s) : s->lit, s->theta0, s->Js0, s->face0);
    /* first guess of theta(t+dt): the rod's own where its integrator has smooth
     * accelerations (generalized-alpha: theta + dt omega + dt^2 alpha/2), else the trend
     * of the last step (not across a light switch).  With the energy-conserving step
     * the trend beats theta + dt omega + dt^2 alpha/2 six-fold (oscill: 5e-3 against
     * 3e-2 rad at the sections): average acceleration leaves a period-2 ringing in omega
     * and alpha that the angles themselves do not carry. */
    if (!lce_rod_predict_theta(s->rod, dt, s->probe_e, s->probe_xi, s->theta1, s->theta1 + s->n_cs)) {
        theta_sections(s, s->theta1);
        if (!restart && s->have_prev)
            for (int i = 0; i < na; i++)
                s->theta1[i] += (s->theta0[i] - s->theta_prev[i]) * dt / s->dt_prev;
    }
    double kscale = 1.0 / p->L;
    int it;
    int converged = 0;
    double change = INFINITY, dth_prev = INFINITY, kscale_in = kscale;
    for (it = 1; it <= p->split_max; it++) {
        if (shade) lit1 = lce_split_shade_end(s, it == 1, dt, restart);
        lce_light_surface(p, jbar, na, lit1, s->theta1, s->Js1, s->face1);
        t0 = now();
        int rc = lce_photo_step(s->ph, dt, s->Js0, s->face0, s->Js1, s->face1);
        s->st.t_photo += now() - t0;
        if (rc != LCE_OK) return fail_at(s, "photochemistry", dt, NAN, rc);
        const double *T = NULL;
        if (s->ht) {
            t0 = now();
            rc = lce_heat_step(s->ht, dt, s->ph->H, s->ph->H1, restart);
            s->st.t_heat += now() - t0;
            if (rc != LCE_OK) return fail_at(s, "heat", dt, NAN, rc);
            T = s->ht->T;
        }
        lce_photo_strain(p, na, nz, s->ph->nc, T, s->eps_cs, s->kap_cs);
        if (!all_finite(s->eps_cs, na) || !all_finite(s->kap_cs, na))
            return fail_at(s, "strain moments", dt, NAN, LCE_ENAN);
        /* Converged before the rod: the strain moments the rod was given last time are
         * reproduced (to split_tol, relative to the curvature scale), so the rod's answer
         * to them stands. */
        if (it > 1) {
            double din = 0.0;
            for (int i = 0; i < ncs; i++) {
                din = fmax(din, fabs(s->kap_cs[i] - s->kin_prev[i]) / kscale_in);
                din = fmax(din, fabs(s->eps_cs[i] - s->ein_prev[i]));
            }
            if (din <= p->split_tol) {
                converged = 1;
                break;
            }
        }
        memcpy(s->kin_prev, s->kap_cs, (size_t)ncs * sizeof(double));
        memcpy(s->ein_prev, s->eps_cs, (size_t)ncs * sizeof(double));
        t0 = now();
        s->st.rod_calls++;
        rc = lce_rod_step(s->rod, dt, s->eps_cs, s->kap_cs);   /* sections 0..ncs-1 */
        s->st.t_rod += now() - t0;
        s->st.newton_iters += s->rod->newton_iters;
        if (rc != LCE_OK) return fail_at(s, "rod", dt, s->rod->residual, rc);
        /* convergence of the staggered iteration */
        double kmax = kscale, dk = 0.0, dl = 0.0, dth = 0.0;
        for (int e = 0; e < n; e++) {
            double k = s->rod->kappa[e], l = s->rod->stretch[e];
            if (fabs(k) > kmax) kmax = fabs(k);
            if (fabs(k - s->kap_it[e]) > dk) dk = fabs(k - s->kap_it[e]);
            if (fabs(l - s->lam_it[e]) > dl) dl = fabs(l - s->lam_it[e]);
            s->kap_it[e] = k;
            s->lam_it[e] = l;
        }
        double thmax = 1.0;
        double *th_new = s->th_new;
        theta_sections(s, th_new);
        for (int i = 0; i < na; i++) {
            if (fabs(th_new[i] - s->theta1[i]) > dth) dth = fabs(th_new[i] - s->theta1[i]);
            if (fabs(th_new[i]) > thmax) thmax = fabs(th_new[i]);
        }
        memcpy(s->theta1, th_new, (size_t)na * sizeof(double));
        change = fmax(dk / kmax, dl);
        kscale_in = kmax;
        /* Converged: curvature and stretch stopped changing, or the angle fed to the
         * light reproduces itself -- measured, or estimated for the next iteration from
         * the observed contraction rho of this fixed-point iteration (the remaining
         * error is at most rho/(1 - rho) times the last change) -- or the light does
         * not see the angle at all (dark). */
        double rho = it > 1 ? dth / dth_prev : 1.0;
        double dth_next = rho < 0.5 ? rho / (1.0 - rho) * dth : dth;
        dth_prev = dth;
        if ((it > 1 && change <= p->split_tol) || dth_next <= p->split_tol * thmax || jbar == 0.0) {
            converged = 1;
            break;
        }
    }
    s->last_split_iters = converged ? it : p->split_max;
    s->st.split_iters += s->last_split_iters;
    if (!converged) return fail_at(s, "split iteration", dt, change, LCE_ESPLIT);
    if (s->last_split_iters > s->st.split_iters_max) s->st.split_iters_max = s->last_split_iters;
    return LCE_OK;
}

void lce_split_accept(lce_split *s, double dt)
{
    lce_split_decay_step(s, dt);   /* reads n_c at both ends of the step */
    lce_photo_accept(s->ph);
    if (s->ht) lce_heat_accept(s->ht);
    for (int i = 0; i <= s->n_s; i++) {
        s->a_old[2 * i] = s->rod->ax[i];
        s->a_old[2 * i + 1] = s->rod->ay[i];
    }
    lce_rod_accept(s->rod);
    if (s->shd) lce_split_shade_accept(s);
    memcpy(s->theta_prev, s->theta0, (size_t)s->n_all * sizeof(double));
    s->have_prev = 1;
    theta_sections(s, s->theta0);
    s->t += dt;
    s->dt_prev = dt;
    s->st.steps++;
    if (dt < s->st.dt_min_used) s->st.dt_min_used = dt;
    if (dt > s->st.dt_max_used) s->st.dt_max_used = dt;
    s->st.dt3_sum += dt * dt * dt;
}

/* ---- error estimate (adapt = on) ---------------------------------------------- */

/* Error estimator vector: the rod's inputs, strain moments at the cross-sections, as
 * strains (kappa_s h/2). */
static void est_vector(const lce_split *s, double *y)
{
    for (int i = 0; i < s->n_cs; i++) {
        y[2 * i] = s->eps_cs[i];
        y[2 * i + 1] = s->kap_cs[i] * 0.5 * s->p->h;
    }
}

/* Weighted max-norm of the local error estimate of the step just computed (<= 1: accept),
 * or -1 when there is not yet enough history. */
static double est_error(lce_split *s, double dt)
{
    const lce_params *p = s->p;
    double err = -1.0;
    if (p->inertia && s->st.steps > 0) {
        /* Newmark / generalized-alpha: e ~ err_coef dt^2 |a_{n+1} - a_n| (rod.h) */
        err = 0.0;
        double c = dt * dt * s->rod->err_coef;
        for (int i = 0; i <= s->n_s; i++) {
            double ex = c * fabs(s->rod->ax[i] - s->a_old[2 * i]);
            double ey = c * fabs(s->rod->ay[i] - s->a_old[2 * i + 1]);
            double sc = p->atol * p->L + p->rtol * p->L;
            double r = fmax(ex, ey) / sc;
            if (r > err) err = r;
        }
    }
    if (s->n_hist < 3) return err;
    est_vector(s, s->y_new);
    double t3 = s->t + dt, t2 = s->t_hist[0], t1 = s->t_hist[1], tz = s->t_hist[2];
    const double *y2 = s->y_hist, *y1 = s->y_hist + s->ny, *y0 = s->y_hist + 2 * s->ny;
    double e2 = 0.0;
    for (int k = 0; k < s->ny; k++) {
        /* third divided difference on (tz, t1, t2, t3) */
        double d01 = (y1[k] - y0[k]) / (t1 - tz), d12 = (y2[k] - y1[k]) / (t2 - t1);
        double d23 = (s->y_new[k] - y2[k]) / (t3 - t2);
        double dd2a = (d12 - d01) / (t2 - tz), dd2b = (d23 - d12) / (t3 - t1);
        double dd3 = (dd2b - dd2a) / (t3 - tz);
        double lte = 0.5 * dt * dt * dt * fabs(dd3); /* h^3/12 * 6 DD3 */
        double sc = p->atol + p->rtol * fabs(s->y_new[k]);
        if (lte / sc > e2) e2 = lte / sc;
    }
    return fmax(err, e2);
}

static void push_history(lce_split *s)
{
    int ny = s->ny;
    memmove(s->y_hist + ny, s->y_hist, 2 * (size_t)ny * sizeof(double));
    est_vector(s, s->y_hist);
    s->t_hist[2] = s->t_hist[1];
    s->t_hist[1] = s->t_hist[0];
    s->t_hist[0] = s->t;
    if (s->n_hist < 3) s->n_hist++;
}

/* ---- output rows ---------------------------------------------------------------- */

static const char *const HIST_COLS[] = {
    "t", "tip_x", "tip_y", "stress", "nc_avg", "T_max", "E_kin", "E_el", "E_tot",
    "tip_theta", "nc_probe", "T_probe", "deps_probe", "kappa_s_probe", "dt", "split_iters",
    "E_grav", "W_light", "W_diss", "W_num", "tip_vy"};
#define NHIST ((int)(sizeof HIST_COLS / sizeof HIST_COLS[0]))
static const char *const SHAPE_COLS[] = {"t", "S", "x", "y", "theta"};
#define SHAPE_MIN 40   /* points a shape row block has at least (nodes + in between) */
static const char *const PROF_COLS[] = {"t", "z", "nc", "T"};

/* The values of one history row (HIST_COLS) of the accepted state, dt the step taken. */
/* T_max: the beam's largest temperature, to third order in the mesh (docs/output.md).
 * In each layer, the quadratic through three neighbouring cross-sections (probe excluded)
 * that share one lit value (T has no conduction along S and jumps at a lit edge) is
 * maximized over the stretch it stands for: at each end of a run of sections of one lit
 * value that ends on a node (the beam's ends S = 0, L and the lit edges the mesh puts nodes
 * on), the three nearest, extrapolated to the node (the line through two in a run of two);
 * at every local maximum, it and its neighbours over their span.  The sections' own values
 * bound it from below. */
static double quad_max(const lce_split *s, const double *T, int j, int k0, int m, double a, double b)
{
    const int nz = s->n_z;
    double x[3], y[3], best = -INFINITY;
    for (int i = 0; i < m; i++) x[i] = s->S_cs[k0 + i], y[i] = T[(size_t)(k0 + i) * nz + j];
    double at[3] = {a, b, a};
    int na = 2;
    if (m == 3) {   /* the vertex of the parabola, if inside [a, b] */
        double d1 = (y[1] - y[0]) / (x[1] - x[0]), d2 = (y[2] - y[1]) / (x[2] - x[1]);
        double c2 = (d2 - d1) / (x[2] - x[0]);
        if (c2 < 0) {
            double xv = 0.5 * (x[0] + x[1]) - d1 / (2.0 * c2);
            if (xv > a && xv < b) at[na++] = xv;
        }
    }
    for (int q = 0; q < na; q++) {   /* Lagrange form at at[q] */
        double v = 0.0;
        for (int u = 0; u < m; u++) {
            double w = 1.0;
            for (int c = 0; c < m; c++)
                if (c != u) w *= (at[q] - x[c]) / (x[u] - x[c]);
            v += w * y[u];
        }
        best = fmax(best, v);
    }
    return best;
}

static double beam_tmax(const lce_split *s, const double *T)
{
    const int nz = s->n_z, n = s->n_cs;
    const double *lit = s->lit;
    double tmax = -INFINITY;
    for (int i = 0; i < n * nz; i++) tmax = fmax(tmax, T[i]);
    for (int j = 0; j < nz; j++) {
        for (int a = 0, b; a < n; a = b + 1) {   /* each run of sections of one lit value */
            for (b = a; b + 1 < n && lit[b + 1] == lit[a]; b++) {}
            const int m = b - a + 1 < 3 ? b - a + 1 : 3, nq = s->nq;
            if (m < 2) continue;
            if (a % nq == 0)   /* the run starts at a node: the beam's end or a lit edge */
                tmax = fmax(tmax, quad_max(s, T, j, a, m, s->S[a / nq], s->S_cs[a]));
            if ((b + 1) % nq == 0)
                tmax = fmax(tmax, quad_max(s, T, j, b - m + 1, m, s->S_cs[b], s->S[b / nq + 1]));
        }
        for (int i = 1; i + 1 < n; i++) {   /* the local maxima between sections */
            const double *y = T + j;
            double yi = y[(size_t)i * nz];
            if (yi < y[(size_t)(i - 1) * nz] || yi < y[(size_t)(i + 1) * nz]) continue;
            if (lit[i - 1] != lit[i] || lit[i + 1] != lit[i]) continue;
            tmax = fmax(tmax, quad_max(s, T, j, i - 1, 3, s->S_cs[i - 1], s->S_cs[i + 1]));
        }
    }
    return tmax;
}

static void history_values(const lce_split *s, double dt, double *v_out)
{
    const lce_params *p = s->p;
    const lce_rod *r = s->rod;
    const int n = s->n_s, nz = s->n_z, nq = s->nq, pc = s->n_cs; /* pc: the probe section */
    const double *nc = s->ph->nc0;
    const double *T = s->ht ? s->ht->T_n : NULL;
    double ncv = 0.0, tmax = T ? -INFINITY : NAN;
    for (int c = 0; c < s->n_cs; c++) { /* volume mean with the element quadrature */
        double m = 0.0;
        for (int j = 0; j < nz; j++) m += nc[(size_t)c * nz + j];
        ncv += m / nz * (s->S[c / nq + 1] - s->S[c / nq]) / nq;
    }
    if (T)
        tmax = beam_tmax(s, T);
    const double *ncp = nc + (size_t)pc * nz;
    const double *Tp = T ? T + (size_t)pc * nz : NULL;
    double ncm = 0.0, tm = NAN;
    for (int j = 0; j < nz; j++) ncm += ncp[j];
    ncm /= nz;
    if (Tp) {
        tm = 0.0;
        for (int j = 0; j < nz; j++) tm += Tp[j];
        tm /= nz;
    }
    /* eps_p top layer minus bottom layer at the probe (Fig. 5d) */
    double dep = 0.0;
    if (p->effects != LCE_FX_THERMAL) dep += -p->C_ch * (ncp[nz - 1] - ncp[0]);
    if (Tp && p->effects != LCE_FX_CHEMICAL) dep += -p->C_th * (Tp[nz - 1] - Tp[0]);
    double v[NHIST] = {s->t, r->x[n], r->y[n], r->fx[0] / lce_area(p), ncv / p->L, tmax,
                       r->E_kin, r->E_el, r->E_kin + r->E_el + r->E_grav, r->theta[n],
                       ncm, tm, dep, s->kap_cs[pc], dt, (double)s->last_split_iters,
                       r->E_grav, r->W_light, r->W_diss, r->W_num, r->vy[n]};
    memcpy(v_out, v, sizeof v);
}

int lce_split_history_cols(const char *const **cols)
{
    *cols = HIST_COLS;
    return NHIST;
}

void lce_split_history_values(const lce_split *s, double dt, double *v) { history_values(s, dt, v); }

static void history_row(lce_split *s, lce_table *tb, double dt, const lce_split_run_opts *ro)
{
    double v[NHIST];
    history_values(s, dt, v);
    if (tb->open) lce_table_row(tb, v);
    if (ro && ro->row) ro->row(ro->row_ctx, v, NHIST);
    lce_split_window_record(s);
}

/* lce_split_run_at: the rows asked for at the times reached (t_ev included them). */
static void rows_at(lce_split *s, double dt, double eps_t)
{
    split_at *a = &s->at;
    while (a->k < a->n && s->t >= a->t[a->k] - eps_t) {
        double v[NHIST];
        history_values(s, dt, v);
        a->fn(a->ctx, a->k++, v);
    }
}

int lce_split_history_ncol(void) { return NHIST; }

const char *lce_split_history_col(int i) { return i >= 0 && i < NHIST ? HIST_COLS[i] : NULL; }

static void shape_rows(const lce_split *s, lce_table *sh, lce_table *pr)
{
    if (!sh->open) return;   /* a run without files (lce_split_run_ex, out = NULL) */
    const lce_rod *r = s->rod;
    /* every node, and on coarse meshes points in between (>= SHAPE_MIN rows a shape) */
    const int sub = (SHAPE_MIN + s->n_s - 1) / s->n_s;
    for (int e = 0; e < s->n_s; e++)
        for (int k = 0; k < sub; k++) {   /* xi = 0 is node e itself */
            double xi = (double)k / sub, v[5] = {s->t, s->S[e] + xi * (s->S[e + 1] - s->S[e])};
            lce_rod_shape_at(r, e, xi, &v[2], &v[3], &v[4]);
            lce_table_row(sh, v);
        }
    double tip[5] = {s->t, s->S[s->n_s], r->x[s->n_s], r->y[s->n_s], r->theta[s->n_s]};
    lce_table_row(sh, tip);
    const int nz = s->n_z;
    const double *ncp = s->ph->nc0 + (size_t)s->n_cs * nz;
    const double *Tp = s->ht ? s->ht->T_n + (size_t)s->n_cs * nz : NULL;
    double dz = s->p->h / nz;
    for (int j = 0; j < nz; j++) {
        double v[4] = {s->t, -0.5 * s->p->h + (j + 0.5) * dz, ncp[j], Tp ? Tp[j] : NAN};
        lce_table_row(pr, v);
    }
}

/* ---- the time loop ---------------------------------------------------------------- */

/* The first k*every beyond t + eps (events closer than eps count as reached). */
static double next_multiple(double t, double every, long *k, double eps)
{
    while ((double)(*k) * every <= t + eps) (*k)++;
    return (double)(*k) * every;
}

/* Write a checkpoint of the accepted state (checkpoint.h): the tables flushed first, so
 * that their whole-row lengths it records are on disk. */
static int checkpoint(lce_split *s, lce_out *out, lce_table *const *tabs, int ntab)
{
    lce_state st;
    lce_ckpt_meta m;
    if (!out) return LCE_OK;   /* in memory (lce_split_run_at): no folder, no checkpoint */
    memset(&m, 0, sizeof m);
    m.t = s->t;
    for (int i = 0; i < ntab; i++) {
        if (!tabs[i]->open) continue;
        if (lce_table_flush(tabs[i]) != LCE_OK) return LCE_EIO;
        snprintf(m.tab[m.ntab], sizeof m.tab[0], "%.31s", tabs[i]->name);
        m.tab_bytes[m.ntab++] = tabs[i]->flushed;
    }
    lce_split_state(s, &st);
    return lce_ckpt_write(out, s->p, &st, &m);
}

int lce_split_run(lce_split *s, lce_out *out, volatile sig_atomic_t *stop,
                  lce_progress_fn progress, void *ctx)
{
    lce_split_run_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.out = out;
    ro.stop = stop;
    ro.progress = progress;
    ro.ctx = ctx;
    ro.t_until = INFINITY;
    return lce_split_run_ex(s, &ro);
}

/* The history rows a run from t = 0 to t_end makes at most: one at t = 0, one at each
 * output time and each light switch, one at t_end. */
long lce_split_history_rows_max(const lce_params *p)
{
    const double eps_t = 1e-9 * fmin(p->dt_out, p->dt);
    long k = 0, n = 2;
    for (double t = next_multiple(0.0, p->dt_out, &k, eps_t); t < p->t_end + eps_t; t = next_multiple(t, p->dt_out, &k, eps_t))
        n++;
    for (double t = lce_light_next_switch(p, eps_t); t < p->t_end + eps_t; t = lce_light_next_switch(p, t + eps_t))
        n++;
    return n;
}

int lce_split_run_ex(lce_split *s, const lce_split_run_opts *ro)
{
    const lce_params *p = s->p;
    lce_out *out = ro->out;
    volatile sig_atomic_t *stop = ro->stop;
    lce_progress_fn progress = ro->progress;
    void *ctx = ro->ctx;
    /* the tables live in s (zeroed at alloc; closing an unopened table: no-op), opened by
     * the first call with a folder, kept open while the run is paused at t_until */
    lce_table *hist = &s->run_tab[0], *shp = &s->run_tab[1], *prof = &s->run_tab[2];
    lce_table *const tabs[] = {hist, shp, prof};
    int want_shapes = p->dt_shape > 0;   /* shape times are events (steps land) with or without files */
    int rc = out && !hist->open ? lce_table_open(hist, out, "history", NHIST, HIST_COLS) : LCE_OK;
    if (rc == LCE_OK && want_shapes && out && !shp->open) {
        rc = lce_table_open(shp, out, "shapes", 5, SHAPE_COLS);
        if (rc == LCE_OK) rc = lce_table_open(prof, out, "profiles", 4, PROF_COLS);
    }
    if (rc != LCE_OK) {
        lce_table_close(hist);
        lce_table_close(shp);
        lce_table_close(prof);
        s->fail_stage = "output";
        return LCE_EIO;
    }
    const double dt_max = p->dt;
    /* after a restart (t = 0, light switch) the solution has a kink: start small */
    const double dt_restart = p->adapt ? fmax(p->dt_min, 1e-2 * dt_max) : dt_max;
    const double eps_t = 1e-9 * fmin(p->dt_out, dt_max);
    split_ctl *c = &s->ctl;
    if (!c->started) {
        s->dt_ceil = dt_max;
        history_row(s, hist, 0.0, ro);
        if (want_shapes) shape_rows(s, shp, prof);
        if (s->at.n) rows_at(s, 0.0, eps_t);
        c->dt_try = dt_restart;
        c->k_out = c->k_shape = 0;
        c->t_out = next_multiple(0.0, p->dt_out, &c->k_out, eps_t);
        c->t_shape = want_shapes ? next_multiple(0.0, p->dt_shape, &c->k_shape, eps_t) : INFINITY;
        c->t_sw = lce_light_next_switch(p, eps_t);
        c->restart = 1;
        c->started = 1;
    }
    c->wall_before = s->st.wall_s;
    double wall0 = now(), last_prog = wall0, out_time = 0.0, last_ckpt = wall0;
    rc = LCE_OK;
    const double t_stop = fmin(p->t_end, ro->t_until);
    while (s->t < t_stop - eps_t) {
        if ((stop && *stop) || (ro->cancel && atomic_load_explicit(ro->cancel, memory_order_relaxed))) {
            rc = LCE_EINTR; s->fail_stage = "interrupted"; s->fail_t = s->t; break;
        }
        double t_ev = fmin(fmin(c->t_out, c->t_shape), fmin(c->t_sw, p->t_end));
        if (s->at.k < s->at.n) t_ev = fmin(t_ev, s->at.t[s->at.k]);
        double h = fmin(c->dt_try, s->dt_ceil), rem = t_ev - s->t;
        int land = 0;
        if (rem <= h * (1.0 + 1e-9)) { h = rem; land = 1; }
        else if (rem < 2.0 * h) h = 0.5 * rem;
        rc = lce_split_step(s, h, c->restart);
        if (rc == LCE_OK && p->adapt) {
            double err = est_error(s, h);
            if (err > 1.0) {
                s->st.rejected_steps++;
                s->st.rejected_error++;
                lce_rod_reject(s->rod);
                c->dt_try = h * fmax(0.2, 0.9 * pow(err, -1.0 / 3.0));
                if (c->dt_try < p->dt_min) {
                    rc = LCE_EDTMIN; s->fail_stage = "error control"; s->fail_t = s->t + h;
                    s->fail_res = err;
                    break;
                }
                continue;
            }
            c->dt_try = err < 0 ? 2.0 * h : h * fmin(2.0, fmax(0.2, 0.9 * pow(fmax(err, 1e-12), -1.0 / 3.0)));
            if (land && c->dt_try < h) c->dt_try = h; /* a landing step is short by choice */
        }
        if (rc != LCE_OK) {
            s->st.rejected_steps++;
            s->st.rejected_solver++;
            c->dt_try = 0.5 * h;
            if (c->dt_try < p->dt_min) break; /* keep the stage's own code and message */
            rc = LCE_OK;
            continue;
        }
        if (s->dt_cap > 0.0) s->dt_ceil = lce_split_dt_follow(p, dt_max, lce_photo_max_rate(s->ph, h), s->dt_cap);
        lce_split_accept(s, h);
        if (land) s->t = t_ev;
        if (!p->adapt) c->dt_try = fmin(dt_max, 2.0 * c->dt_try); /* back to dt after a rejection */
        c->restart = 0;
        if (p->adapt) push_history(s);
        double to = now();
        int at_switch = s->t >= c->t_sw - eps_t;
        if (at_switch) { /* the light jumps: restart the history and the step size */
            c->restart = 1;
            s->n_hist = 0;
            c->dt_try = fmin(c->dt_try, dt_restart);
            c->t_sw = lce_light_next_switch(p, fmax(s->t, c->t_sw) + eps_t);
        }
        int at_out = s->t >= c->t_out - eps_t;
        if (at_out || at_switch || s->t >= p->t_end) history_row(s, hist, h, ro);
        if (at_out) c->t_out = next_multiple(s->t, p->dt_out, &c->k_out, eps_t);
        if (s->at.n) {
            rows_at(s, h, eps_t);
            if (s->at.k == s->at.n) break;   /* the last time asked for: done */
        }
        if (s->t >= c->t_shape - eps_t) {
            shape_rows(s, shp, prof);
            c->t_shape = next_multiple(s->t, p->dt_shape, &c->k_shape, eps_t);
        }
        double t1 = now();
        if (out && at_out && t1 - last_ckpt >= c->ckpt_every && s->t < p->t_end - eps_t) {
            s->st.wall_s = c->wall_before + (to - wall0 - out_time);
            if (checkpoint(s, out, tabs, 3) != LCE_OK) { rc = LCE_EIO; s->fail_stage = "output"; break; }
            last_ckpt = t1 = now();
        }
        out_time += t1 - to;
        if (progress && t1 - last_prog > 0.25) {
            progress(ctx, s->t, p->t_end, s->st.steps, t1 - wall0);
            last_prog = t1;
        }
    }
    s->st.t_out = out_time;
    s->st.wall_s = c->wall_before + (now() - wall0 - out_time);
    /* stopped at t_until before t_end: the run goes on at the next call, its tables open */
    if (rc == LCE_OK && isfinite(ro->t_until) && s->t < p->t_end - eps_t) return LCE_OK;
    /* the last accepted state, whatever ended the run: a run can be continued from it */
    int r0 = out ? checkpoint(s, out, tabs, 3) : LCE_OK;
    int r1 = lce_table_close(hist), r2 = lce_table_close(shp), r3 = lce_table_close(prof);
    if (rc == LCE_OK && (r0 || r1 || r2 || r3)) { rc = LCE_EIO; s->fail_stage = "output"; }
    if (rc == LCE_OK) lce_split_window_finish(s);
    lce_split_decay_finish(s);   /* the bound over the steps taken, whatever ended the run */
    return rc;
}

int lce_split_run_at(lce_split *s, const double *times, int n, lce_split_row_fn fn, void *ctx,
                     volatile sig_atomic_t *stop)
{
    const lce_params *p = s->p;
    const double eps_t = 1e-9 * fmin(p->dt_out, p->dt);
    if (n < 1 || !times || !fn || s->ctl.started) return LCE_EARG;
    for (int i = 0; i < n; i++)
        if (!(times[i] >= 0.0) || times[i] > p->t_end + eps_t || (i && !(times[i] > times[i - 1])))
            return LCE_EARG;
    s->at = (split_at){times, n, 0, fn, ctx};
    int rc = lce_split_run(s, NULL, stop, NULL, NULL);
    if (rc == LCE_OK && s->at.k < s->at.n) rc = LCE_EARG;   /* cannot happen: t_end is the last event */
    s->at = (split_at){0};
    return rc;
}

int lce_split_resume(lce_split *s, const lce_params *was)
{
    const lce_params *p = s->p;
    split_ctl *c = &s->ctl;
    const double eps_t = 1e-9 * fmin(p->dt_out, p->dt);
    c->started = 1;
    /* changed output intervals: the next output (shape) time from here on */
    if (p->dt_out != was->dt_out) {
        c->k_out = (long)floor(s->t / p->dt_out);
        c->t_out = next_multiple(s->t, p->dt_out, &c->k_out, eps_t);
    }
    if (p->dt_shape != was->dt_shape) {
        c->k_shape = p->dt_shape > 0 ? (long)floor(s->t / p->dt_shape) : 0;
        c->t_shape = p->dt_shape > 0 ? next_multiple(s->t, p->dt_shape, &c->k_shape, eps_t) : INFINITY;
    }
    return s->t < p->t_end - eps_t ? LCE_OK : LCE_EARG;
}

/* ---- accessors ------------------------------------------------------------------- */

double lce_split_time(const lce_split *s) { return s->t; }

void lce_split_set_checkpoint_every(lce_split *s, double seconds) { s->ctl.ckpt_every = seconds; }

void lce_split_get_stats(const lce_split *s, lce_split_stats *st) { *st = s->st; }

void lce_split_failure(const lce_split *s, const char **stage, double *t, double *residual)
{
    if (stage) *stage = s->fail_stage;
    if (t) *t = s->fail_t;
    if (residual) *residual = s->fail_res;
}

const lce_warnings *lce_split_warnings(const lce_split *s) { return &s->warn; }

const lce_params *lce_split_params(const lce_split *s) { return s->p; }

const double *lce_split_section_theta(const lce_split *s, int *n)
{
    if (n) *n = s->n_all;
    return s->theta0;
}
