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
 * moments and energies by EI/L, time by t_scale = sqrt(rho A L^4/EI); the only large number
 * left is EA/(EI/L^2) = 12 L^2/h^2, which enters only as its inverse (compliance), so
 * every Jacobian entry is O(1/dS) or smaller and dgbtrf's partial pivoting is safe.
 *
 * Quasi-static (inertia = off): the equilibrium equations above (rod_static.c); dynamics
 * (inertia = on): the energy-conserving Newmark step of rod_ec.c.  Both are solved by
 * Newton with LU reuse (rod_newton.c); the quasi-static clamped-free rod without gravity
 * in closed form (rod_cf.c).  The files and the private state: rod_impl.h.
 */
#include "rod.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"
#include "lce_assert.h"
#include "lce_error.h"
#include "rod_impl.h"

/* ---- output ------------------------------------------------------------------------- */

/* theta at the cross-sections of state u by the element's own interpolation */
static void sections(const lce_rod *r, rod_theta_fn theta, const double *u, double *thq)
{
    for (int e = 0; e < r->n_s; e++)
        for (int q = 0; q < r->nq; q++) thq[r->nq * e + q] = theta(r, u, e, r->xi[q]);
}

static void publish(lce_rod *r, rod_priv *P, const double *eb, const double *ks)
{
    const int n = P->n;
    const double L = P->L, ts = P->t_scale;
    const double *u = P->u;
    double ek = 0.0, ee = 0.0, eg = 0.0;
    for (int i = 0; i <= n; i++) {
        r->x[i] = u[5 * i] * L;
        r->y[i] = u[5 * i + 1] * L;
        r->theta[i] = u[5 * i + 2];
        const double *v = P->v + 3 * i, *a = P->acc + 3 * i;
        r->vx[i] = v[0] * L / ts;
        r->vy[i] = v[1] * L / ts;
        r->omega[i] = v[2] / ts;
        r->ax[i] = a[0] * L / (ts * ts);
        r->ay[i] = a[1] * L / (ts * ts);
        r->ang_acc[i] = a[2] / (ts * ts);
        ek += 0.5 * (P->m[i] * (v[0] * v[0] + v[1] * v[1]) + P->Jr[i] * v[2] * v[2]);
        if (i < n) {   /* off-diagonal part of the mass: -mo |v_i - v_{i+1}|^2 / 2 */
            double mo = MASS_MIX * P->ds[i] / 6.0, ex = v[0] - v[3], ey = v[1] - v[4];
            ek -= 0.5 * mo * (ex * ex + ey * ey);
        }
        eg += P->m[i] * P->g * u[5 * i + 1];
    }
    eg -= P->Fx * u[5 * n] + P->Fy * u[5 * n + 1];   /* dead tip load: -F . r(L) */
    for (int e = 0; e < n; e++) {
        const double *f = u + 5 * e + 3, ds = P->ds[e];
        chord k;
        rod_chord(u[5 * e + 2], u[5 * e + 7], &k);
        double kap = (u[5 * e + 7] - u[5 * e + 2]) / ds, Mt = kap - ks[e] * L;
        double fc = dot2(f, k.c), fe[2] = {f[0], f[1]}, Mr = Mt;
        if (P->dyn) {   /* force at t_{n+1}: (N c + Q c_perp)/|c|^2, N with eta A deps/dt */
            double cc = dot2(k.c, k.c), Nt = P->N_cur[e] + P->a * P->zeta * P->ed[e];
            fc = P->N_cur[e];
            fe[0] = (Nt * k.c[0] - P->Q_cur[e] * k.c[1]) / cc;
            fe[1] = (Nt * k.c[1] + P->Q_cur[e] * k.c[0]) / cc;
            Mr = Mt + P->zeta * (P->v[3 * e + 5] - P->v[3 * e + 2]) / ds;   /* + eta I dkappa/dt */
        }
        P->Np[e] = fc;
        P->Mp[e] = Mt;
        r->fx[e] = fe[0] * P->Fs;
        r->fy[e] = fe[1] * P->Fs;
        r->stretch[e] = 1.0 + eb[e] + fc / P->a;
        r->kappa[e] = kap / L;
        r->M[e] = Mr * P->Es;
        ee += ds * (0.5 * Mt * Mt + 0.5 * fc * fc / P->a);
    }
    memcpy(r->theta_q, P->thq, (size_t)(r->nq * n) * sizeof(double));
    r->E_kin = ek * P->Es;
    r->E_el = ee * P->Es;
    r->E_grav = eg * P->Es;
}

/* Elastic energy (scaled) of the published element forces Np, Mp (or their accepted
 * copies): sum dS [M^2/2 + N^2/(2 EA)]. */
static double elastic_energy(const rod_priv *P, const double *Np, const double *Mp)
{
    double ee = 0.0;
    for (int e = 0; e < P->n; e++)
        ee += P->ds[e] * (0.5 * Mp[e] * Mp[e] + 0.5 * Np[e] * Np[e] / P->a);
    return ee;
}

/* The light's work over the step just computed (scaled, into P->dWl): with the elastic
 * forces at both ends, -sum dS [N_mean (eps_bar_{n+1} - eps_bar_n) + M_mean (kappa_s,{n+1}
 * - kappa_s,n)], N_mean = (N_n + N_{n+1})/2 (M likewise).  The elastic energy is
 * quadratic, so E_el,{n+1} - E_el,n = sum dS [N_mean (dD1 - deps_bar) + M_mean (dkappa -
 * dkappa_s)] exactly: the rest of the balance is the work of the internal forces. */
static void ledger_step(rod_priv *P, const double *eb, const double *ks)
{
    double w = 0.0;
    for (int e = 0; e < P->n; e++)
        w -= P->ds[e] * (0.5 * (P->Np_acc[e] + P->Np[e]) * (eb[e] - P->eb_acc[e]) +
                         0.5 * (P->Mp_acc[e] + P->Mp[e]) * (ks[e] - P->ks_acc[e]) * P->L);
    P->dWl = w;
}

/* The ledger of the accepted state into r (SI): W_light, W_diss accumulated, W_num the
 * remainder W_light - W_diss - (E - E(0)), E = E_kin + E_el + E_grav. */
static void ledger_publish(lce_rod *r, const rod_priv *P)
{
    r->W_light = P->W_light * P->Es;
    r->W_diss = P->W_diss * P->Es;
    r->W_num = r->W_light - r->W_diss - (r->E_kin + r->E_el + r->E_grav - P->E0 * P->Es);
}

/* The accepted state u_acc at rest is the start of the run: its sections, published
 * state, elastic forces and the energy the ledger counts from. */
static void start_state(lce_rod *r, rod_priv *P)
{
    const size_t nqn = (size_t)(r->nq * P->n) * sizeof(double);
    memcpy(P->u, P->u_acc, (size_t)P->N * sizeof *P->u);
    sections(r, rod_theta_linear, P->u_acc, P->thq_acc);
    memcpy(P->thq, P->thq_acc, nqn);
    publish(r, P, P->eb_acc, P->ks_acc);
    memcpy(P->Np_acc, P->Np, (size_t)P->n * sizeof(double));
    memcpy(P->Mp_acc, P->Mp, (size_t)P->n * sizeof(double));
    P->E0 = (r->E_kin + r->E_el + r->E_grav) / P->Es;
    ledger_publish(r, P);
}

/* ---- life cycle --------------------------------------------------------------------- */

lce_rod *lce_rod_alloc(const lce_params *p, const double *S, int n_s, int *rc)
{
    if (rc) *rc = LCE_EARG;
    if (!p || !S || n_s < 1) return NULL;
    for (int i = 0; i < n_s; i++) if (!(S[i + 1] > S[i])) return NULL;
    if (!(p->L > 0 && p->h > 0 && p->w > 0 && p->E > 0 && p->rho > 0)) return NULL;
    if (rc) *rc = LCE_ENOMEM;
    lce_rod *r = lce_calloc(1, sizeof *r);
    rod_priv *P = lce_calloc(1, sizeof *P);
    if (!r || !P) { lce_free(r); lce_free(P); return NULL; }
    r->priv = P;
    r->p = p;
    r->n_s = n_s;
    const int n = n_s, N = 5 * n + 3, nn = n + 1;
    P->n = n;
    P->N = N;
    double **nodal[] = {&r->S, &r->x, &r->y, &r->theta, &r->vx, &r->vy, &r->omega,
                        &r->ax, &r->ay, &r->ang_acc, &P->m, &P->Jr};
    double **elem[] = {&r->fx, &r->fy, &r->stretch, &r->kappa, &r->M, &P->ds, &P->eb_acc,
                       &P->ks_acc, &P->eb_cur, &P->ks_cur, &P->eb_sub, &P->ks_sub,
                       &P->N_cur, &P->Q_cur, &P->N_acc, &P->Q_acc, &P->ed, &P->edd, &P->ed_acc,
                       &P->edd_acc, &P->Np, &P->Mp, &P->Np_acc, &P->Mp_acc};
    double **full[] = {&P->u, &P->u_acc, &P->R, &P->du, &P->ut, &P->uh1, &P->uh2};
    double **node3[] = {&P->v, &P->acc, &P->v_acc, &P->a_acc, &P->an, &P->an_acc, &P->an_prev,
                        &P->offa, &P->dkv};
    int fail = 0;
    for (size_t k = 0; k < sizeof nodal / sizeof *nodal; k++)
        fail |= !(*nodal[k] = lce_calloc((size_t)nn, sizeof(double)));
    for (size_t k = 0; k < sizeof elem / sizeof *elem; k++)
        fail |= !(*elem[k] = lce_calloc((size_t)n, sizeof(double)));
    for (size_t k = 0; k < sizeof full / sizeof *full; k++)
        fail |= !(*full[k] = lce_calloc((size_t)N, sizeof(double)));
    for (size_t k = 0; k < sizeof node3 / sizeof *node3; k++)
        fail |= !(*node3[k] = lce_calloc((size_t)(3 * nn), sizeof(double)));
    fail |= !(P->pre = lce_calloc((size_t)(PRE * n), sizeof(double)));
    r->nq = p->quad_s == 2 ? 2 : 1;
    const size_t nqn = (size_t)(r->nq * n);
    fail |= !(r->theta_q = lce_calloc(nqn, sizeof(double))) | !(P->ebq = lce_calloc(nqn, sizeof(double))) |
            !(P->ksq = lce_calloc(nqn, sizeof(double))) | !(P->thq = lce_calloc(nqn, sizeof(double))) |
            !(P->thq_acc = lce_calloc(nqn, sizeof(double))) | !(P->ebq_acc = lce_calloc(nqn, sizeof(double))) |
            !(P->ksq_acc = lce_calloc(nqn, sizeof(double)));
    P->J = lce_band_alloc(N, KB, KB);
    if (fail || !P->J) { lce_rod_free(r); return NULL; }

    const double L = p->L, A = lce_area(p), I = lce_inertia(p), EI = p->E * I;
    P->L = L;
    P->t_scale = sqrt(p->rho * A * L * L * L * L / EI);
    P->Fs = EI / (L * L);
    P->Es = EI / L;
    P->a = p->E * A / P->Fs;
    P->g = p->gravity * P->t_scale * P->t_scale / L;
    P->c = p->damping * P->t_scale;
    P->zeta = p->eta / (p->E * P->t_scale);
    P->clamp_end = p->bc == LCE_BC_CLAMPED_CLAMPED;
    if (!P->clamp_end) {
        P->Fx = p->tip_force_x / P->Fs;
        P->Fy = p->tip_force_y / P->Fs;
    }
    P->lf = 1.0;
    P->dyn = p->inertia != 0;
    memcpy(r->S, S, (size_t)nn * sizeof *S);
    for (int e = 0; e < n; e++) {
        P->ds[e] = (S[e + 1] - S[e]) / L;
        P->m[e] += 0.5 * P->ds[e];
        P->m[e + 1] += 0.5 * P->ds[e];
    }
    for (int i = 0; i <= n; i++) P->Jr[i] = P->m[i] * I / (A * L * L);
    if (!P->clamp_end) P->m[n] += p->tip_mass / (p->rho * A * L);   /* a point: no J */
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
    memcpy(P->eb_cur, P->eb_acc, (size_t)n * sizeof(double));
    memcpy(P->ks_cur, P->ks_acc, (size_t)n * sizeof(double));
    if (r->nq == 1) r->xi[0] = 0.5;
    else {
        r->xi[0] = 0.5 - 0.5 / sqrt(3.0);
        r->xi[1] = 0.5 + 0.5 / sqrt(3.0);
    }
    P->need_init = P->dyn;
    P->fresh = 1;
    /* rod_solver = newton: Newton also where the closed form is exact (the benchmark's
     * full model); dynamics is Newton either way */
    lce_rod_set_method(r, p->rod_solver == LCE_RODSOLVE_NEWTON && !P->dyn ? LCE_ROD_STATIC
                                                                          : LCE_ROD_AUTO);
    start_state(r, P);
    r->load_substeps = 1;
    if (rc) *rc = LCE_OK;
    return r;
}

void lce_rod_free(lce_rod *r)
{
    if (!r) return;
    rod_priv *P = r->priv;
    double *all[] = {r->S, r->x, r->y, r->theta, r->vx, r->vy, r->omega, r->ax, r->ay,
                     r->ang_acc, r->fx, r->fy, r->stretch, r->kappa, r->M, r->theta_q};
    for (size_t k = 0; k < sizeof all / sizeof *all; k++) lce_free(all[k]);
    if (P) {
        double *pa[] = {P->ds, P->m, P->Jr, P->u, P->u_acc, P->v, P->acc, P->v_acc,
                        P->a_acc, P->R, P->du, P->ut, P->uh1, P->uh2, P->eb_acc, P->ks_acc, P->eb_cur,
                        P->ks_cur, P->eb_sub, P->ks_sub, P->N_cur, P->Q_cur, P->N_acc,
                        P->Q_acc, P->pre, P->ebq, P->ksq, P->thq, P->thq_acc, P->ebq_acc, P->ksq_acc,
                        P->an, P->an_acc, P->an_prev, P->offa, P->dkv, P->ed, P->edd, P->ed_acc, P->edd_acc,
                        P->Np, P->Mp, P->Np_acc, P->Mp_acc};
        for (size_t k = 0; k < sizeof pa / sizeof *pa; k++) lce_free(pa[k]);
        lce_band_free(P->J);
        lce_free(P);
    }
    lce_free(r);
}

/* ---- the method table (selected once at alloc, see rod.h) -------------------------- */

/* The method table: one entry per method, each defined beside its solver. */
static const rod_method *const METHODS[] = {
    [LCE_ROD_EXACT_CF] = &rod_method_exact_cf,
    [LCE_ROD_EXACT_CF4] = &rod_method_exact_cf4,
    [LCE_ROD_STATIC] = &rod_method_static,
    [LCE_ROD_NEWMARK] = &rod_method_newmark,
    [LCE_ROD_GALPHA] = &rod_method_galpha,
};
#define NMETHODS ((int)(sizeof METHODS / sizeof *METHODS))

/* Whether method m fits the scene: its mode, the statics it relies on, its sections. */
static int method_fits(const lce_rod *r, const rod_method *m)
{
    const rod_priv *P = r->priv;
    if (m->dyn != P->dyn) return 0;
    if (m->needs_f0 && (P->clamp_end || r->p->gravity != 0.0 || P->Fx != 0.0 || P->Fy != 0.0))
        return 0;
    if (m->rho < 0 && !(r->p->rho_inf < 1.0)) return 0;
    return !m->needs_nq || m->needs_nq == r->nq;
}

/* The default: the most accurate method that fits, in this order. */
static lce_rod_method default_method(const lce_rod *r)
{
    static const lce_rod_method ORDER[] = {LCE_ROD_EXACT_CF4, LCE_ROD_EXACT_CF, LCE_ROD_GALPHA,
                                           LCE_ROD_NEWMARK, LCE_ROD_STATIC};
    for (size_t k = 0; k < sizeof ORDER / sizeof *ORDER; k++)
        if (method_fits(r, METHODS[ORDER[k]])) return ORDER[k];
    return LCE_ROD_STATIC;
}

int lce_rod_default_order(const lce_params *p)
{
    /* method_fits for the order-4 closed form: quasi-static, two Gauss sections, no
     * force at the free end (clamped-free, no gravity, no tip load), rod_solver = auto;
     * else Newton's 2 */
    return !p->inertia && p->quad_s == 2 && p->bc == LCE_BC_CLAMPED_FREE && p->gravity == 0.0 &&
                   p->tip_force_x == 0.0 && p->tip_force_y == 0.0 && p->rod_solver != LCE_RODSOLVE_NEWTON
               ? 4
               : 2;
}

int lce_rod_set_method(lce_rod *r, lce_rod_method m)
{
    rod_priv *P = r->priv;
    if (m == LCE_ROD_AUTO) m = default_method(r);
    if ((int)m < 0 || (int)m >= NMETHODS || !METHODS[m] || !method_fits(r, METHODS[m]))
        return LCE_EARG;
    P->meth = METHODS[m];
    r->method = P->meth->name;
    r->order_S = P->meth->order_S;
    rod_ga_set(&P->ga, P->meth->rho < 0 ? r->p->rho_inf : 1.0);
    r->err_coef = P->ga.err;
    P->lu_ok = 0;
    P->j_at_u = 0;
    return LCE_OK;
}

/* ---- the step: lce_rod_step, accept, reject ----------------------------------- */

/* Element means of the section inputs: the midpoint value (nq = 1) or the 2-point Gauss
 * mean (nq = 2), what the linear-theta element takes (eqs. 10-11). */
void rod_element_means(const lce_rod *r, const double *ebq, const double *ksq, double *eb,
                          double *ks)
{
    const int nq = r->nq;
    LCE_ASSERT(nq == 1 || nq == 2);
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
    const double dts = dt / P->t_scale;
    if (dyn && !(dts > 0)) return LCE_EARG;  /* before any state change */
    P->started = 1;
    memcpy(P->ebq, eps_bar, (size_t)(r->nq * n) * sizeof *eps_bar);
    memcpy(P->ksq, kappa_s, (size_t)(r->nq * n) * sizeof *kappa_s);
    rod_element_means(r, eps_bar, kappa_s, P->eb_cur, P->ks_cur);
    const double *eb = P->eb_cur, *ks = P->ks_cur;
    if (P->need_init) {   /* N_0 = EA (eps - eps_bar) of the initial shape, eq. (10) */
        const double e_before = elastic_energy(P, P->Np_acc, P->Mp_acc);
        for (int e = 0; e < n; e++) {
            P->eb_acc[e] = eb[e];
            P->ks_acc[e] = ks[e];
            P->N_acc[e] = P->a * (rod_axial_strain(P, P->u_acc, e) - eb[e]);
            P->Q_acc[e] = 0.0;
            P->Np_acc[e] = P->N_acc[e];
            P->Mp_acc[e] = (P->u_acc[5 * e + 7] - P->u_acc[5 * e + 2]) / P->ds[e] - ks[e] * P->L;
        }
        /* the first inputs act on the shape at rest: their work is the jump of E_el */
        P->W_light += elastic_energy(P, P->Np_acc, P->Mp_acc) - e_before;
        if (P->ga.uses_a) {   /* one band LU, kept for the first step */
            if ((rc = rod_init_accel(P, eb, ks, dts)) != LCE_OK) return rc;
            r->n_factor++;
        }
        P->need_init = 0;
        P->fresh = 1;
    }
    P->r_at_u = 0;
    if (P->bad || P->fresh) {
        memcpy(P->u, P->u_acc, (size_t)N * sizeof *P->u);
        if (dyn) rod_ga_start(P, dts);   /* the time integrator's predictor */
        if (P->bad) P->lu_ok = 0;
        if (dyn && P->lu_ok) {   /* reuse across steps, unless it failed lately */
            P->lu_old = P->lu_skip == 0;
            if (P->lu_skip > 0) {
                P->lu_skip--;
                P->lu_ok = 0;
            }
        }
        if (dyn) rod_prep_step(P, dts);
        if (P->meth->newton && !P->bad) rod_predict(P, dyn, dts, eb, ks);
    }
    P->dt_cur = dts;
    P->fresh = 0;
    r->load_substeps = 1;
    rc = P->meth->solve(r, P, dts, eb, ks, &iters);
    r->newton_iters = iters;
    r->newton_total += iters;
    P->bad = rc != LCE_OK;
    if (rc) return rc;
    if (dyn) rod_finish_dynamic(P, dts, eb);
    sections(r, P->meth->theta, P->u, P->thq);
    publish(r, P, eb, ks);
    ledger_step(P, eb, ks);
    return LCE_OK;
}

/* The iterate's state and its accepted copy, field by field: accept copies each pair one
 * way, reject the other, so that the two can never list different fields. */
static void state_copy(const lce_rod *r, rod_priv *P, int to_acc)
{
    const size_t nn = (size_t)P->N, n3 = (size_t)(3 * (P->n + 1)), ne = (size_t)P->n,
                 nqe = (size_t)(r->nq * P->n);
    const struct { double *cur, *acc; size_t n; } f[] = {
        {P->u, P->u_acc, nn},       {P->v, P->v_acc, n3},       {P->acc, P->a_acc, n3},
        {P->eb_cur, P->eb_acc, ne}, {P->ks_cur, P->ks_acc, ne}, {P->N_cur, P->N_acc, ne},
        {P->Q_cur, P->Q_acc, ne},   {P->thq, P->thq_acc, nqe},  {P->ebq, P->ebq_acc, nqe},
        {P->ksq, P->ksq_acc, nqe},  {P->an, P->an_acc, n3},     {P->ed, P->ed_acc, ne},
        {P->edd, P->edd_acc, ne},
    };
    for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
        memcpy(to_acc ? f[k].acc : f[k].cur, to_acc ? f[k].cur : f[k].acc, f[k].n * sizeof(double));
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
    const size_t n3 = (size_t)(3 * (P->n + 1)) * sizeof(double), ne = (size_t)P->n * sizeof(double);
    memcpy(P->an_prev, P->an_acc, n3);   /* before an_acc takes the new step's */
    state_copy(r, P, 1);
    memcpy(P->Np_acc, P->Np, ne);
    memcpy(P->Mp_acc, P->Mp, ne);
    P->W_light += P->dWl;
    P->W_diss += P->dWd;
    P->dWl = P->dWd = 0.0;
    P->lf_acc = 1.0;
    ledger_publish(r, P);
    P->fresh = 1;
}

void lce_rod_reject(lce_rod *r)
{
    rod_priv *P = r->priv;
    state_copy(r, P, 0);
    P->dWl = P->dWd = 0.0;
    P->fresh = 1;
    P->bad = 0;
    publish(r, P, P->eb_acc, P->ks_acc);
}

/* ---- between the nodes; the discrete equations (tests, diagnostics) ----------- */

/* Shape inside element e at local coordinate xi in [0, 1], from the element's own
 * interpolation (the method's: rod_shape_linear, shape_cf4). */
void lce_rod_shape_at(const lce_rod *r, int e, double xi, double *x, double *y, double *th)
{
    const rod_priv *P = r->priv;
    LCE_ASSERT(e >= 0 && e < r->n_s && xi >= 0.0 && xi <= 1.0);
    P->meth->shape(r, e, xi, x, y, th);
}

double lce_rod_theta_at(const lce_rod *r, int e, double xi)
{
    const rod_priv *P = r->priv;
    LCE_ASSERT(e >= 0 && e < r->n_s && xi >= 0.0 && xi <= 1.0);
    return P->meth->theta(r, P->u, e, xi);
}

int lce_rod_set_shape(lce_rod *r, const double *x, const double *y, const double *theta)
{
    rod_priv *P = r->priv;
    if (P->started || x[0] != 0.0 || y[0] != 0.0 || theta[0] != 0.0) return LCE_EARG;
    for (int i = 0; i <= P->n; i++) {
        if (!isfinite(x[i]) || !isfinite(y[i]) || !isfinite(theta[i])) return LCE_EARG;
        P->u_acc[5 * i] = x[i] / P->L;
        P->u_acc[5 * i + 1] = y[i] / P->L;
        P->u_acc[5 * i + 2] = theta[i];
    }
    for (int e = 0; e < P->n; e++) P->u_acc[5 * e + 3] = P->u_acc[5 * e + 4] = 0.0;
    start_state(r, P);
    return LCE_OK;
}

int lce_rod_predict_theta(const lce_rod *r, double dt, int e, double xi, double *thq, double *th_e)
{
    rod_priv *P = r->priv;
    double *up = P->ut;   /* scratch between solves */
    if (!P->dyn || !rod_ga_predict_angles(P, dt / P->t_scale, up)) return 0;
    for (int k = 0; k < r->n_s; k++)
        for (int q = 0; q < r->nq; q++) thq[r->nq * k + q] = P->meth->theta(r, up, k, r->xi[q]);
    *th_e = P->meth->theta(r, up, e, xi);
    return 1;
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
    double rn, dts = dt / P->t_scale;
    int dyn = P->dyn && dts > 0;
    if (dyn) rod_prep_step(P, dts);
    rod_element_means(r, eps_bar, kappa_s, P->eb_sub, P->ks_sub);   /* scratch */
    return rod_evaluate(P, u, dyn, dts, P->eb_sub, P->ks_sub, res, jac, &rn);
}

void lce_rod_state(lce_rod *r, lce_state *st)
{
    rod_priv *P = r->priv;
    const size_t n = (size_t)P->n, N = (size_t)P->N, nn = n + 1, nqn = (size_t)r->nq * n;
    /* published state (lce_rod): what the split, the history and the next step read */
    LCE_STATE_D(st, "rod.x", r->x, nn);
    LCE_STATE_D(st, "rod.y", r->y, nn);
    LCE_STATE_D(st, "rod.theta", r->theta, nn);
    LCE_STATE_D(st, "rod.theta_q", r->theta_q, nqn);
    LCE_STATE_D(st, "rod.vx", r->vx, nn);
    LCE_STATE_D(st, "rod.vy", r->vy, nn);
    LCE_STATE_D(st, "rod.omega", r->omega, nn);
    LCE_STATE_D(st, "rod.ax", r->ax, nn);
    LCE_STATE_D(st, "rod.ay", r->ay, nn);
    LCE_STATE_D(st, "rod.ang_acc", r->ang_acc, nn);
    LCE_STATE_D(st, "rod.fx", r->fx, n);
    LCE_STATE_D(st, "rod.fy", r->fy, n);
    LCE_STATE_D(st, "rod.stretch", r->stretch, n);
    LCE_STATE_D(st, "rod.kappa", r->kappa, n);
    LCE_STATE_D(st, "rod.M", r->M, n);
    LCE_STATE_D(st, "rod.E_kin", &r->E_kin, 1);
    LCE_STATE_D(st, "rod.E_el", &r->E_el, 1);
    LCE_STATE_D(st, "rod.E_grav", &r->E_grav, 1);
    LCE_STATE_I(st, "rod.newton_iters", &r->newton_iters, 1);
    LCE_STATE_L(st, "rod.newton_total", &r->newton_total, 1);
    LCE_STATE_D(st, "rod.residual", &r->residual, 1);
    LCE_STATE_I(st, "rod.load_substeps", &r->load_substeps, 1);
    LCE_STATE_I(st, "rod.n_hist", &r->n_hist, 1);
    LCE_STATE_D(st, "rod.res_hist", r->res_hist, LCE_ROD_HIST);
    LCE_STATE_L(st, "rod.n_factor", &r->n_factor, 1);
    LCE_STATE_L(st, "rod.n_solve", &r->n_solve, 1);
    LCE_STATE_D(st, "rod.W_light", &r->W_light, 1);
    LCE_STATE_D(st, "rod.W_diss", &r->W_diss, 1);
    LCE_STATE_D(st, "rod.W_num", &r->W_num, 1);
    /* private: iterates, accepted state, predictor history, inputs, Newmark data */
    LCE_STATE_D(st, "rod.u", P->u, N);
    LCE_STATE_D(st, "rod.u_acc", P->u_acc, N);
    LCE_STATE_D(st, "rod.uh1", P->uh1, N);
    LCE_STATE_D(st, "rod.uh2", P->uh2, N);
    LCE_STATE_D(st, "rod.hh1", &P->hh1, 1);
    LCE_STATE_D(st, "rod.hh2", &P->hh2, 1);
    LCE_STATE_D(st, "rod.R", P->R, N);
    LCE_STATE_D(st, "rod.du", P->du, N);
    LCE_STATE_D(st, "rod.ut", P->ut, N);
    LCE_STATE_I(st, "rod.r_at_u", &P->r_at_u, 1);
    LCE_STATE_D(st, "rod.rn_u", &P->rn_u, 1);
    LCE_STATE_D(st, "rod.v", P->v, 3 * nn);
    LCE_STATE_D(st, "rod.acc", P->acc, 3 * nn);
    LCE_STATE_D(st, "rod.v_acc", P->v_acc, 3 * nn);
    LCE_STATE_D(st, "rod.a_acc", P->a_acc, 3 * nn);
    LCE_STATE_D(st, "rod.eb_acc", P->eb_acc, n);
    LCE_STATE_D(st, "rod.ks_acc", P->ks_acc, n);
    LCE_STATE_D(st, "rod.eb_cur", P->eb_cur, n);
    LCE_STATE_D(st, "rod.ks_cur", P->ks_cur, n);
    LCE_STATE_D(st, "rod.eb_sub", P->eb_sub, n);
    LCE_STATE_D(st, "rod.ks_sub", P->ks_sub, n);
    LCE_STATE_D(st, "rod.ebq", P->ebq, nqn);
    LCE_STATE_D(st, "rod.ksq", P->ksq, nqn);
    LCE_STATE_D(st, "rod.ebq_acc", P->ebq_acc, nqn);
    LCE_STATE_D(st, "rod.ksq_acc", P->ksq_acc, nqn);
    LCE_STATE_D(st, "rod.thq", P->thq, nqn);
    LCE_STATE_D(st, "rod.thq_acc", P->thq_acc, nqn);
    LCE_STATE_D(st, "rod.dt_cur", &P->dt_cur, 1);
    LCE_STATE_D(st, "rod.N_cur", P->N_cur, n);
    LCE_STATE_D(st, "rod.Q_cur", P->Q_cur, n);
    LCE_STATE_D(st, "rod.N_acc", P->N_acc, n);
    LCE_STATE_D(st, "rod.Q_acc", P->Q_acc, n);
    LCE_STATE_D(st, "rod.pre", P->pre, PRE * n);
    /* generalized-alpha and Kelvin-Voigt: the Newmark acceleration state, the strain
     * rates, the step constants, the elastic forces of the published state */
    LCE_STATE_D(st, "rod.an", P->an, 3 * nn);
    LCE_STATE_D(st, "rod.an_acc", P->an_acc, 3 * nn);
    LCE_STATE_D(st, "rod.an_prev", P->an_prev, 3 * nn);
    LCE_STATE_D(st, "rod.offa", P->offa, 3 * nn);
    LCE_STATE_D(st, "rod.dkv", P->dkv, 3 * nn);
    LCE_STATE_D(st, "rod.ed", P->ed, n);
    LCE_STATE_D(st, "rod.edd", P->edd, n);
    LCE_STATE_D(st, "rod.ed_acc", P->ed_acc, n);
    LCE_STATE_D(st, "rod.edd_acc", P->edd_acc, n);
    LCE_STATE_D(st, "rod.Np", P->Np, n);
    LCE_STATE_D(st, "rod.Mp", P->Mp, n);
    LCE_STATE_D(st, "rod.Np_acc", P->Np_acc, n);
    LCE_STATE_D(st, "rod.Mp_acc", P->Mp_acc, n);
    LCE_STATE_D(st, "rod.kvs", &P->kvs, 1);
    LCE_STATE_D(st, "rod.kvi", &P->kvi, 1);
    LCE_STATE_D(st, "rod.kbc", &P->kbc, 1);
    LCE_STATE_D(st, "rod.lf", &P->lf, 1);
    LCE_STATE_D(st, "rod.lf_acc", &P->lf_acc, 1);
    /* the energy ledger */
    LCE_STATE_D(st, "rod.dWl", &P->dWl, 1);
    LCE_STATE_D(st, "rod.dWd", &P->dWd, 1);
    LCE_STATE_D(st, "rod.ledger_W_light", &P->W_light, 1);
    LCE_STATE_D(st, "rod.ledger_W_diss", &P->W_diss, 1);
    LCE_STATE_D(st, "rod.E0", &P->E0, 1);
    LCE_STATE_I(st, "rod.started", &P->started, 1);
    LCE_STATE_I(st, "rod.need_init", &P->need_init, 1);
    LCE_STATE_I(st, "rod.fresh", &P->fresh, 1);
    LCE_STATE_I(st, "rod.bad", &P->bad, 1);
    /* the band LU Newton reuses across steps (its reuse changes the iterates) */
    LCE_STATE_I(st, "rod.lu_ok", &P->lu_ok, 1);
    LCE_STATE_I(st, "rod.lu_dyn", &P->lu_dyn, 1);
    LCE_STATE_D(st, "rod.lu_dt", &P->lu_dt, 1);
    LCE_STATE_I(st, "rod.j_at_u", &P->j_at_u, 1);
    LCE_STATE_I(st, "rod.lu_old", &P->lu_old, 1);
    LCE_STATE_I(st, "rod.lu_skip", &P->lu_skip, 1);
    LCE_STATE_D(st, "rod.J.ab", P->J->ab, (size_t)P->J->ldab * (size_t)P->J->n);
    LCE_STATE_I(st, "rod.J.ipiv", P->J->ipiv, P->J->n);
    LCE_STATE_D(st, "rod.J.rdiag", P->J->rdiag, P->J->n);
}
