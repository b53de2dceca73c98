/* split_decay.c -- decay = off: a bound on what the dropped cis relaxation would change,
 * carried along the run from its own state, and a warning where it exceeds the target.
 *
 * decay = off drops -n_c/tau in eq. (2) and the indirect heating (U - Delta) n_c/tau in
 * eq. (4).  Let u = n_off - n_on >= 0 at a point (same light at the surface; the change
 * of the angle the light sees is of second order).  With depth x from the lit face,
 * J = J0 e^{-U}, U = (1/d) int_0^x (1 - n_c), the dropped term makes the full model's
 * layers above x less bleached: U_on - U_off = (1/d) int_0^x u <= D(x), so
 * J_off e^{-D} <= J_on <= J_off, and eq. (2) gives
 *   du/dt = -Gamma J_on u + Gamma (J_off - J_on)(1 - n_off) + n_on/tau
 *        <= -e^{-D} Gamma J_off u + D dn_off/dt + n_off/tau.
 * Over an accepted step (n -> n', r = (1 - n')/(1 - n) = e^{-Gamma int J_off dt} exactly
 * for decay = off) the bound v >= u advances as
 *   v' = r^{e^{-D'}} v + dt n'/tau + D' (n' - n),   D' = (dz/d) sum of v' from the lit face
 * (the source's right-end value: n_off and D only grow; D' by two fixed-point passes).
 * Under steady light v saturates at ~1/(Gamma J tau) where the layer is bleached, and
 * grows as t n/tau where it is dark: t_end/tau is the bound only of the weakly lit.
 * The heat source changes by |dH| <= zeta J_off (v + (1 - n_off) D) + |U - Delta| n/tau
 * (more trans absorbs more, eq. 4), pointwise.  What the scenes measure (eqs. 1, 10, 11):
 *   curvature  |d kappa_s| <= (12/h^3) [C_ch int |z| v dz + C_th int |z| |dT| dz]; the
 *              thermal one from the quasi-steady profile (heat.c, t_diff << the source's
 *              time scale), |int z dT dz| <= (1/k_a) int |w| |dH| dz, w = z^3/6 - h^2 z/8
 *              (-k_a T'' = dH - mean, insulated faces: the Robin faces' share is O(Bi));
 *   extension  |d eps_bar| <= C_ch <v> + C_th dT_m, the mean dT_m from its own balance
 *              rho c_s h dT_m/dt = int dH dz - 2 G_b dT_m/(1 + Bi) (exact over the step
 *              for the step's larger source; the faces of the quasi-steady profile sit up
 *              to O(Bi) below the mean, Bi = h_c h/k_a);
 *   a free tip |d r_tip| <= int (L - S) |d kappa| dS + int |d eps_bar| dS (clamped-free,
 *              the rod quasi-static: kappa follows kappa_s);
 *   the stress of a clamped-clamped beam |d sigma| <= E (1/L) int |d eps_bar| dS.
 * The largest value over the steps taken is compared at the end with the target (tol, in
 * L, for a free tip; 1e-3 of the final stress for clamped-clamped) and said in one line.
 * Measured against decay = on at the same discretization (tests/decay_bound.sh,
 * docs/accuracy.md): bound/actual 1.1 .. 3.1 on bend's and photostress's variants.
 * Quasi-static runs only (inertia = on: not evaluated, see alloc).
 */
#include "split_impl.h"

#include <math.h>
#include <string.h>

#include "lce_alloc.h"

#define STRESS_TARGET 1e-3    /* photostress: history within 1e-3 of saturation */

int lce_split_decay_alloc(lce_split *s)
{
    /* inertia = on: the derivation's quasi-static response does not hold (a vibration's
     * phase integrates a small change of the curvature: oscill's tip moves by 1.1e-3 L
     * with decay = on where this bound says 1.3e-5 L); not evaluated (docs/accuracy.md) */
    if (s->p->decay || s->p->inertia) return LCE_OK;
    const size_t n = (size_t)s->n_cs * (size_t)s->n_z;
    s->dcy_v = lce_calloc(n, sizeof(double));
    s->dcy_T = lce_calloc((size_t)s->n_cs, sizeof(double));
    s->dcy_Q = lce_calloc((size_t)s->n_cs, sizeof(double));
    s->dcy_l = lce_calloc(n, sizeof(double));
    s->dcy_D = lce_calloc(6 * (size_t)s->n_z, sizeof(double));   /* scratch: D', v before the step, weights, dH */
    return s->dcy_v && s->dcy_l && s->dcy_T && s->dcy_Q && s->dcy_D ? LCE_OK : LCE_ENOMEM;
}

void lce_split_decay_free(lce_split *s)
{
    lce_free(s->dcy_v);
    lce_free(s->dcy_l);
    lce_free(s->dcy_T);
    lce_free(s->dcy_Q);
    lce_free(s->dcy_D);
    s->dcy_v = s->dcy_l = s->dcy_T = s->dcy_Q = s->dcy_D = NULL;
}

/* One column over the step (file header), in order from the lit face: the upper bound v
 * and the lower bound l of u; D[] = D'.  The source's weight over the step, the exact
 * int e^{-a (t' - s)} ds / dt = (1 - r)/(-ln r) for a rate a constant over it. */
static void column_v(int n_z, int face, double c, double dt_tau, const double *n0, const double *n1,
                     double *v, double *l, double *D, double *vold)
{
    const int j0 = face > 0 ? n_z - 1 : 0, dj = face > 0 ? -1 : 1;
    memcpy(vold, v, (size_t)n_z * sizeof *v);
    for (int j = 0; j < n_z; j++) D[j] = 0.0;
    for (int pass = 0; pass < 2; pass++) {
        double cum = 0.0;   /* (dz/d) sum of v over the layers before this one */
        for (int k = 0, j = j0; k < n_z; k++, j += dj) {
            const double a = 1.0 - n0[j], b = 1.0 - n1[j];
            double r = a > 0.0 ? b / a : 1.0;
            r = r < 0.0 ? 0.0 : r > 1.0 ? 1.0 : r;
            const double rl = pow(r, exp(-D[j]));
            const double om = rl < 1.0 ? (rl > 0.0 ? -(1.0 - rl) / log(rl) : 0.0) : 1.0;
            const double dn = n1[j] > n0[j] ? n1[j] - n0[j] : 0.0;
            v[j] = rl * vold[j] + om * dt_tau * n1[j] + D[j] * dn;
            D[j] = cum + c * v[j];   /* for the next pass: the layer itself counted whole */
            cum += c * v[j];
            if (pass == 1) {
                const double oml = r < 1.0 ? (r > 0.0 ? -(1.0 - r) / log(r) : 0.0) : 1.0;
                const double src = n0[j] - fmax(v[j], vold[j]);
                l[j] = r * l[j] + oml * dt_tau * (src > 0.0 ? src : 0.0);
                if (l[j] > v[j]) l[j] = v[j];
            }
        }
    }
}

/* max |sum_j g_j x_j| over x_j in [lo_j, hi_j] */
static double moment_bound(int n, const double *g, const double *lo, const double *hi)
{
    double up = 0.0, dn = 0.0;
    for (int j = 0; j < n; j++) {
        const double a = g[j] * lo[j], b = g[j] * hi[j];
        up += fmax(a, b);
        dn += fmin(a, b);
    }
    return fmax(fabs(up), fabs(dn));
}

/* The bound on the scene's measure from the state after an accepted step: v (cis), the
 * heat source's change and the mean temperature's; into *chem and *heat (m for a free
 * tip, Pa for clamped-clamped). */
static void measure(lce_split *s, double dt, double *chem, double *heat)
{
    const lce_params *p = s->p;
    const int nz = s->n_z, ncs = s->n_cs;
    const double h = p->h, dz = h / nz, c = dz / p->d, L = p->L;
    const double cch = p->effects == LCE_FX_THERMAL ? 0.0 : fabs(p->C_ch);
    const double cth = p->effects == LCE_FX_CHEMICAL || !s->ht ? 0.0 : fabs(p->C_th);
    /* the faces lose 2 G_b dT_m less the quasi-steady profile's O(Bi) dip at the faces */
    const double rc = p->rho * p->c_s * h, G2 = s->ht ? 2.0 * s->ht->G_b / (1.0 + s->ht->Bi) : 0.0;
    const double decay_T = G2 > 0.0 ? exp(-G2 * dt / rc) : 1.0;
    const int cc = p->bc == LCE_BC_CLAMPED_CLAMPED;
    double sc = 0.0, sh = 0.0;
    double *gz = s->dcy_D + 2 * nz, *gw = gz + nz, *Hl = gw + nz, *Hu = Hl + nz;
    for (int j = 0; j < nz; j++) {
        const double z = -0.5 * h + (j + 0.5) * dz;
        gz[j] = z * dz;                                   /* the first moment's weight */
        gw[j] = (z * z * z / 6.0 - h * h * z / 8.0) * dz;  /* the quasi-steady profile's */
    }
    for (int i = 0; i < ncs; i++) {
        const double *n0 = s->ph->nc0 + (size_t)i * nz, *n1 = s->ph->nc + (size_t)i * nz;
        const double *J = s->ph->J + (size_t)i * nz;
        double *v = s->dcy_v + (size_t)i * nz, *l = s->dcy_l + (size_t)i * nz, *D = s->dcy_D;
        column_v(nz, s->face1[i], c, dt / p->tau, n0, n1, v, l, D, D + nz);
        double mv = 0.0, Q = 0.0;   /* int v, int |dH| */
        for (int j = 0; j < nz; j++) {
            /* dH = u J_on - (1 - n_off)(J_off - J_on) + (U - Delta) n_on/tau */
            const double ind_a = p->U_minus_Delta * n1[j] / p->tau;
            const double ind_b = p->U_minus_Delta * fmax(n1[j] - v[j], 0.0) / p->tau;
            Hu[j] = p->zeta * J[j] * v[j] + fmax(ind_a, ind_b);
            Hl[j] = p->zeta * J[j] * (l[j] * exp(-D[j]) - (1.0 - n1[j]) * D[j]) + fmin(ind_a, ind_b);
            mv += v[j] * dz;
            Q += fmax(fabs(Hu[j]), fabs(Hl[j])) * dz;
        }
        const double mz = moment_bound(nz, gz, l, v), mw = moment_bound(nz, gw, Hl, Hu);
        /* the mean's balance, exact over the step for the larger of its two ends' sources */
        const double Qs = fmax(Q, s->dcy_Q[i]);
        s->dcy_Q[i] = Q;
        s->dcy_T[i] = G2 > 0.0 ? s->dcy_T[i] * decay_T + Qs / G2 * (1.0 - decay_T)
                               : s->dcy_T[i] + dt * Qs / rc;
        const int el = i / s->nq;
        const double wS = (s->S[el + 1] - s->S[el]) / s->nq, arm = L - s->S_cs[i];
        const double kc = 12.0 / (h * h * h) * cch * mz;   /* moments already carry dz */
        const double kt = 12.0 / (h * h * h) * cth * mw / p->k_a;
        const double ec = cch * mv / h, et = cth * s->dcy_T[i];
        if (cc) {
            sc += p->E * wS * ec / L;
            sh += p->E * wS * et / L;
        } else {
            sc += wS * (arm * kc + ec);
            sh += wS * (arm * kt + et);
        }
    }
    *chem = sc;
    *heat = sh;
}

void lce_split_decay_step(lce_split *s, double dt)
{
    if (!s->dcy_v) return;
    double chem, heat;
    measure(s, dt, &chem, &heat);
    if (chem + heat > s->dcy_max) {
        s->dcy_max = chem + heat;
        s->dcy_max_chem = chem;
        s->dcy_max_heat = heat;
        s->dcy_max_t = s->t + dt;
    }
}

double lce_split_decay_bound(const lce_split *s, double *chem, double *heat, double *target)
{
    const lce_params *p = s->p;
    if (!s->dcy_v) {
        if (chem) *chem = 0.0;
        if (heat) *heat = 0.0;
        if (target) *target = 0.0;
        return 0.0;
    }
    double scale = p->L, tgt = p->tol > 0.0 ? p->tol : 1e-4;
    if (p->bc == LCE_BC_CLAMPED_CLAMPED) {
        scale = fabs(s->rod->fx[0] / lce_area(p));
        tgt = STRESS_TARGET;
    }
    const double inv = scale > 0.0 ? 1.0 / scale : (s->dcy_max > 0.0 ? INFINITY : 0.0);
    if (chem) *chem = s->dcy_max_chem * inv;
    if (heat) *heat = s->dcy_max_heat * inv;
    if (target) *target = tgt;
    return s->dcy_max * inv;
}

void lce_split_decay_finish(lce_split *s)
{
    if (!s->dcy_v) return;
    double chem, heat, tgt;
    const double b = lce_split_decay_bound(s, &chem, &heat, &tgt);
    if (!(b > tgt)) return;
    if (s->p->bc == LCE_BC_CLAMPED_CLAMPED)
        lce_warn_add(&s->warn, "decay = off drops the cis relaxation n_c/tau of eq. (2) and its heat (eq. 4): "
                               "the stress may differ by up to %.1e of its final value (cis %.1e, heat %.1e; "
                               "target %g); set decay = on", b, chem, heat, tgt);
    else
        lce_warn_add(&s->warn, "decay = off drops the cis relaxation n_c/tau of eq. (2) and its heat (eq. 4): "
                               "the tip may move by up to %.1e L (cis %.1e, heat %.1e; tol = %g); set "
                               "decay = on", b, chem, heat, tgt);
}

void lce_split_decay_state(lce_split *s, lce_state *st)
{
    if (!s->dcy_v) return;
    const size_t ncs = (size_t)s->n_cs;
    LCE_STATE_D(st, "decay.v", s->dcy_v, ncs * (size_t)s->n_z);
    LCE_STATE_D(st, "decay.l", s->dcy_l, ncs * (size_t)s->n_z);
    LCE_STATE_D(st, "decay.T", s->dcy_T, ncs);
    LCE_STATE_D(st, "decay.Q", s->dcy_Q, ncs);
    LCE_STATE_D(st, "decay.max", &s->dcy_max, 1);
    LCE_STATE_D(st, "decay.max_chem", &s->dcy_max_chem, 1);
    LCE_STATE_D(st, "decay.max_heat", &s->dcy_max_heat, 1);
    LCE_STATE_D(st, "decay.max_t", &s->dcy_max_t, 1);
}
