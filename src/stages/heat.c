/* heat.c -- the heat equation (3) through the thickness, Robin faces (12)-(13).
 *
 * Unknown theta = T - T_env (layer averages).  Conservative finite volumes, n_z cells:
 *   rho c_s dz dtheta_j/dt = F_{j-1/2} - F_{j+1/2} + H_j dz,
 * interior flux F = (k_a/dz)(theta_j - theta_{j+1}); face flux (12)-(13) through the
 * boundary half cell in series with h_c, G_b = 1/(dz/(2 k_a) + 1/h_c):
 *   F_face = G_b (theta_b + H_b dz^2/(6 k_a)).
 * The H term is the curvature of the local quadratic -k_a theta'' = H: it makes the
 * scheme exact for a uniform source at steady state (cell averages of the quadratic
 * profile), keeps the matrix SPD tridiagonal and only lowers the boundary source by at
 * most 1/3 (monotonicity kept).  In matrix form rho c_s dtheta/dt = -K theta + b(H),
 * b = H with the face cells weighted by w = 1 - G_b dz/(6 k_a) (one cell: 2w - 1).
 *
 * CN.  M(delta) = rho c_s/delta I + K (SPD, an M-matrix, identical for every
 * cross-section).  Crank-Nicolson over dt is one backward-Euler half step and an
 * extrapolation:  y = M(dt/2)^{-1} (rho c_s/(dt/2) theta0 + b),  theta1 = 2 y - theta0.
 * After a discontinuity (restart = 1) the Rannacher start: two backward-Euler steps of
 * dt/2 with the same M(dt/2), L-stable.  Monotonicity of that step: M^{-1} >= 0
 * entrywise and M 1 >= rho c_s/delta 1, so theta0 >= 0, H >= 0 give theta1 >= 0, and
 * theta0 <= theta_ss(Hmax) gives theta1 <= theta_ss(Hmax) (no overshoot), and with
 * H = 0 max theta never grows.  One dpttrf per distinct dt (two kept), one dpttrs with
 * n_cs right-hand sides per solve (B = n_z x n_cs column-major = the T layout).
 * Where dt > rho c_s h/G_b (then CN would flip the sign of the slowest, near-uniform
 * mode: dt lambda_min > 2) every step takes the BE path.
 * H is the time average of the source over the step, so b is exact in time.
 * Substeps (lce_heat_set_substep): CN's error on the slowest mode is second order in
 * x = dt 2 G_b/(rho c_s h) >= dt lambda_min, smooth (no ringing) and unseen by the
 * controller; a step is taken as the fewest m equal CN steps with x/m <= x_sub, H held.
 *
 * TWO-SCALE (heat_model = lumped; auto away from source jumps).  The slowest mode of K
 * is near-uniform (rate 2 Bi/t_diff), every other one decays at >= 8/t_diff (discrete,
 * n_z >= 2; pi^2/t_diff in the continuum).  Slave the fast ones to the source: with
 * a = rho c_s dtheta_m/dt (theta_m the layer mean), the quasi-steady profile solves
 *   K theta = b(H) - a c,  c = b(1)  (the discrete -k_a theta'' = H - a; the face
 *   correction takes the local curvature H - a),  mean(theta) = theta_m,
 * two conditions for the two scalars theta_0 and a.  By conservation
 *   F_{j+1/2} = -G_b theta_0 + dz sum_{l<=j} (b_l - a c_l),
 *   theta_j = theta_0 (1 + j G_b dz/k_a) - (dz/k_a) W_j,  W_j = sum_{i<j} F-part,
 * the top face gives one linear equation and the mean the other (alloc: a 2 x 2 system
 * whose solution is a dot product with the layer values of H): a = A(H) + B theta_m,
 * B <= 0, so rho c_s dtheta_m/dt = A(H) + B theta_m is integrated exactly over the step
 * with the step's mean source (energy: exactly dt int H - loss, as CN), and the profile at
 * the end is the quasi-steady one of H1, the source at the end of the step.  Uniform H:
 * exactly the cell averages of the parabola; constant H: CN's steady state (same K).
 * What it drops, why it is bounded: the fast modes' lag behind the source, theta_r =
 * -rho c_s K^{-1} d(theta_qs)/dt, <= (t_diff/pi^2)/t_H of the profile with t_H >= 1/(Gamma J
 * + 1/tau) (bleaching changes n_t J pointwise at most at Gamma J; a quasi-static beam's angle
 * follows it), and a source jump's transient, e^{-8 tau/t_diff} at tau after it; the
 * slow mode's shape is kept to first order in Bi (its O(Bi^2) rest is even in z: no
 * curvature).  The old uniform lumped model dropped theta_qs itself, hence all of the
 * thermal curvature (eq. 11): 1.27e-4 L on the bend tip at 0.05 s.
 */
#include "heat.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"
#include "lce_assert.h"

#define PI 3.14159265358979323846
#define QS_LAG_MAX 1e-4    /* auto: largest lag t_diff/(pi^2 t_H) of the profile */
#define QS_BI_MAX 0.1      /* auto: largest Biot number */
#define QS_SETTLE 3.0      /* auto: CN until this many t_diff after a source jump */

/* heat_model = auto: TWO-SCALE where its dropped lag is below QS_LAG_MAX (heat.h). */
static int choose_lumped(const lce_heat *ht, const lce_params *p)
{
    if (p->heat_model == LCE_HEAT_LUMPED) return 1;
    if (p->heat_model == LCE_HEAT_CN) return 0;
    /* with inertia the light at a section changes at the vibration frequency, which
     * the heat stage does not know: CN */
    return ht->lag <= QS_LAG_MAX && ht->Bi <= QS_BI_MAX && !p->inertia;
}

/* TWO-SCALE constants (heat.c header), in ht->qs: W_j(c), the dot-product weights qA
 * (a = A + B theta_m, A = qA . H) and qX (theta_0 = qX . H + X theta_m), dz f_j (b = f H),
 * alpha_j = 1 + j G_b dz/k_a, then B and X. */
static void qs_setup(lce_heat *ht)
{
    const lce_params *p = ht->p;
    const int n = ht->n_z;
    const double dz = ht->dz, k = p->k_a, Gb = ht->G_b, ga = Gb * dz / k;
    const double w = 1.0 - Gb * dz / (6.0 * k);
    double *Wc = ht->qs, *qA = Wc + n, *qX = qA + n, *f = qX + n, *al = f + n, *sc = al + n;
    double Sc = 0.0, Wlast = 0.0, Wbar = 0.0, S = 0.0, W = 0.0;
    for (int l = 0; l < n; l++) {
        f[l] = n == 1 ? 2.0 * w - 1.0 : (l == 0 || l == n - 1) ? w : 1.0;
        Wc[l] = W;                       /* W_l(c) = sum_{i<l} S_i(c) */
        S += dz * f[l];
        W += S;
        Sc += dz * f[l];
        Wlast += dz * f[l] * (n - 1 - l);
        Wbar += dz / n * f[l] * 0.5 * (n - 1 - l) * (n - l);
    }
    const double m11 = Gb * (2.0 + (n - 1) * ga), m12 = Sc + Gb * dz / k * Wlast;
    const double m21 = 1.0 + 0.5 * ga * (n - 1), m22 = dz / k * Wbar;
    const double D = m11 * m22 - m12 * m21;   /* < 0: -h for h_c = 0 */
    for (int l = 0; l < n; l++) {
        const double r1 = dz * (1.0 + ga * (n - 1 - l));               /* d r1 / d b_l */
        const double wb = dz / k * dz / n * 0.5 * (n - 1 - l) * (n - l); /* d (r2 - theta_m) / d b_l */
        qA[l] = f[l] * (m11 * wb - m21 * r1) / D;
        qX[l] = f[l] * (r1 * m22 - m12 * wb) / D;
    }
    sc[0] = m11 / D;         /* B */
    sc[1] = -m12 / D;        /* X */
    for (int l = 0; l < n; l++) {
        f[l] *= dz;          /* from here on dz f_l, the weight of S_l */
        al[l] = 1.0 + l * ga;
    }
}

lce_heat *lce_heat_alloc(const lce_params *p, int n_cs, int *rc)
{
    if (rc) *rc = LCE_EARG;
    if (!p || n_cs < 1 || p->n_z < 1 || !(p->h > 0.0) || !(p->k_a > 0.0) ||
        !(p->rho * p->c_s > 0.0) || !(p->h_c >= 0.0))
        return NULL;
    if (rc) *rc = LCE_ENOMEM;
    lce_heat *ht = lce_calloc(1, sizeof *ht);
    if (!ht) return NULL;
    size_t n = (size_t)n_cs * (size_t)p->n_z;
    ht->n_cs = n_cs;
    ht->n_z = p->n_z;
    ht->dz = p->h / p->n_z;
    ht->p = p;
    ht->t_diff = p->rho * p->c_s * p->h * p->h / p->k_a;
    ht->Bi = p->h_c * p->h / p->k_a;
    ht->lag = ht->t_diff * (p->Gamma * p->J + (p->decay ? 1.0 / p->tau : 0.0)) / (PI * PI);
    ht->lumped = choose_lumped(ht, p);
    ht->x_sub = INFINITY;
    ht->G_b = p->h_c > 0.0 ? 1.0 / (ht->dz / (2.0 * p->k_a) + 1.0 / p->h_c) : 0.0;
    ht->T_n = lce_calloc(n, sizeof(double));
    ht->T = lce_calloc(n, sizeof(double));
    ht->rhs = lce_calloc(n, sizeof(double));
    ht->loss = lce_calloc((size_t)n_cs, sizeof(double));
    ht->qs = lce_calloc(5 * (size_t)p->n_z + 2, sizeof(double));
    ht->A = lce_sptri_alloc(p->n_z);
    ht->A2 = lce_sptri_alloc(p->n_z);
    if (!ht->T_n || !ht->T || !ht->rhs || !ht->loss || !ht->qs || !ht->A || !ht->A2) {
        lce_heat_free(ht);
        return NULL;
    }
    for (size_t k = 0; k < n; k++) ht->T_n[k] = ht->T[k] = p->T_0;
    qs_setup(ht);
    if (rc) *rc = LCE_OK;
    return ht;
}

void lce_heat_free(lce_heat *ht)
{
    if (!ht) return;
    lce_free(ht->T_n);
    lce_free(ht->T);
    lce_free(ht->rhs);
    lce_free(ht->loss);
    lce_free(ht->qs);
    lce_sptri_free(ht->A);
    lce_sptri_free(ht->A2);
    lce_free(ht);
}

/* Fill and factor M(delta) = rho c_s/delta I + K into t. */
static int factor_M(lce_heat *ht, lce_sptri *t, double delta)
{
    const lce_params *p = ht->p;
    const int n = ht->n_z;
    const double dz = ht->dz, gi = p->k_a / (dz * dz), gb = ht->G_b / dz;
    const double c = p->rho * p->c_s / delta;
    for (int j = 0; j < n; j++) {
        double gl = (j == 0) ? gb : gi, gr = (j == n - 1) ? gb : gi;
        t->d[j] = c + gl + gr;
        if (j < n - 1) t->e[j] = -gi;
    }
    ht->n_factor++;
    return lce_sptri_factor(t) == 0 ? LCE_OK : LCE_ELAPACK;
}

/* The factors of M(dt/2), from one of the two slots (refill the older one if neither). */
static lce_sptri *factors_for(lce_heat *ht, double dt)
{
    LCE_ASSERT(dt > 0.0);
    if (ht->dt_factored == dt && ht->A->factored) { ht->slot_last = 0; return ht->A; }
    if (ht->dt_factored2 == dt && ht->A2->factored) { ht->slot_last = 1; return ht->A2; }
    int s = 1 - ht->slot_last;
    lce_sptri *t = s ? ht->A2 : ht->A;
    double *dtf = s ? &ht->dt_factored2 : &ht->dt_factored;
    *dtf = 0.0;
    if (factor_M(ht, t, 0.5 * dt) != LCE_OK) return NULL;
    *dtf = dt;
    ht->slot_last = s;
    return t;
}

/* TWO-SCALE step (file header): the mean exactly over the step with the mean source H,
 * the quasi-steady profile of the end-of-step source H1 about the new mean. */
static int step_qs(lce_heat *ht, double dt, const double *H, const double *H1)
{
    const lce_params *p = ht->p;
    const int n = ht->n_z;
    const double rc = p->rho * p->c_s, dz = ht->dz, Tenv = p->T_env, C = rc * p->h;
    const double *restrict Wc = ht->qs, *restrict qA = Wc + n, *restrict qX = qA + n;
    const double *restrict fdz = qX + n, *restrict al = fdz + n, *sc = al + n;
    const double B = sc[0], X = sc[1], s = dz / p->k_a;
    /* (e^{B dt/(rho c_s)} - 1)/B: the slow mode over the step (B = 0: no faces) */
    const double dtf = B < 0.0 ? expm1(B * dt / rc) / B : dt / rc;
    int bad = 0;
    for (int i = 0; i < ht->n_cs; i++) {
        const double *restrict h = H + (size_t)i * n, *restrict h1 = H1 + (size_t)i * n;
        const double *restrict Tn = ht->T_n + (size_t)i * n;
        double *restrict T = ht->T + (size_t)i * n;
        double A = 0.0, Q = 0.0, th0 = 0.0, A1 = 0.0, X1 = 0.0;
        for (int j = 0; j < n; j++) {
            A += qA[j] * h[j];
            Q += h[j];
            th0 += Tn[j];
            A1 += qA[j] * h1[j];
            X1 += qX[j] * h1[j];
        }
        th0 = th0 / n - Tenv;
        /* rho c_s dtheta_m/dt = A + B theta_m, exactly */
        const double th1 = th0 + (A + B * th0) * dtf;
        ht->loss[i] = Q * dz * dt - C * (th1 - th0);
        /* the quasi-steady profile of H1 with mean th1 */
        const double a1s = s * (A1 + B * th1), x0 = X1 + X * th1;
        double S = 0.0, W = 0.0;
        for (int j = 0; j < n; j++) {
            T[j] = Tenv + x0 * al[j] + a1s * Wc[j] - s * W;
            S += fdz[j] * h1[j];
            W += S;
        }
        bad |= !isfinite(th1) || !isfinite(x0);
    }
    return bad ? LCE_ENAN : LCE_OK;
}

/* rhs = c*x + b(H), b = H minus the face correction G_b H dz/(6 k_a) in the face cells. */
static void build_rhs(const lce_heat *ht, double c, const double *x, const double *H, double *rhs,
                      double shift)
{
    const int n_z = ht->n_z;
    const double w = 1.0 - ht->G_b * ht->dz / (6.0 * ht->p->k_a);   /* in [2/3, 1] */
    const size_t n = (size_t)ht->n_cs * (size_t)n_z;
    for (size_t k = 0; k < n; k++) rhs[k] = c * (x[k] - shift) + H[k];
    for (int i = 0; i < ht->n_cs; i++) {
        size_t b = (size_t)i * n_z, t = b + (size_t)n_z - 1;
        if (n_z == 1) {
            rhs[b] = c * (x[b] - shift) + H[b] * (2.0 * w - 1.0);
        } else {
            rhs[b] = c * (x[b] - shift) + H[b] * w;
            rhs[t] = c * (x[t] - shift) + H[t] * w;
        }
    }
}

/* Face flux sum for state theta (with T = theta + shift): G_b (theta_b + theta_t + corr). */
static double face_flux(const lce_heat *ht, const double *x, const double *H, int i, double shift)
{
    const int n_z = ht->n_z;
    const double cf = ht->dz * ht->dz / (6.0 * ht->p->k_a);
    size_t b = (size_t)i * n_z, t = b + (size_t)n_z - 1;
    return ht->G_b * ((x[b] - shift) + (x[t] - shift) + cf * (H[b] + H[t]));
}

/* One CN step (or, restart = 1, two BE half steps) of dt from Tn to T (T == Tn allowed);
 * adds the faces' heat loss to ht->loss. */
static int cn_once(lce_heat *ht, double dt, const double *H, int restart, const double *Tn, double *T)
{
    const lce_params *p = ht->p;
    const double Tenv = p->T_env, delta = 0.5 * dt, c = p->rho * p->c_s / delta;
    const int n_z = ht->n_z, n_cs = ht->n_cs;
    const size_t n = (size_t)n_cs * (size_t)n_z;
    lce_sptri *M = factors_for(ht, dt);
    if (!M) return LCE_ELAPACK;
    /* CN keeps the sign of the slowest (near-uniform) mode only if dt lambda_min <= 2;
     * lambda_min <= 2 G_b/(rho c_s h) (Rayleigh quotient of the uniform vector), so past
     * dt = rho c_s h/G_b every step takes the damped BE path (first order, monotone). */
    if (dt * ht->G_b > p->rho * p->c_s * p->h) restart = 1;
    double *y = ht->rhs;
    build_rhs(ht, c, Tn, H, y, Tenv);                  /* y = theta after the BE half step */
    if (lce_sptri_solve(M, y, n_cs, n_z) != 0) return LCE_ELAPACK;
    if (!restart) {
        for (int i = 0; i < n_cs; i++) {   /* section by section: T may be Tn */
            const double f0 = face_flux(ht, Tn, H, i, Tenv);
            for (size_t k = (size_t)i * n_z; k < (size_t)(i + 1) * n_z; k++)
                T[k] = Tenv + (2.0 * y[k] - (Tn[k] - Tenv));   /* CN */
            ht->loss[i] += 0.5 * dt * (f0 + face_flux(ht, T, H, i, Tenv));
        }
    } else {
        for (int i = 0; i < n_cs; i++) ht->loss[i] += delta * face_flux(ht, y, H, i, 0.0);
        for (size_t k = 0; k < n; k++) T[k] = y[k];     /* second BE half step from y */
        build_rhs(ht, c, T, H, y, 0.0);
        if (lce_sptri_solve(M, y, n_cs, n_z) != 0) return LCE_ELAPACK;
        for (int i = 0; i < n_cs; i++) ht->loss[i] += delta * face_flux(ht, y, H, i, 0.0);
        for (size_t k = 0; k < n; k++) T[k] = Tenv + y[k];
    }
    return LCE_OK;
}

/* CN over dt in m equal substeps, m the fewest with x = (dt/m) 2 G_b/(rho c_s h) <= x_sub
 * (heat.h; that x bounds dt lambda_min); restart damps the first substep only. */
static int step_cn(lce_heat *ht, double dt, const double *H, int restart)
{
    const lce_params *p = ht->p;
    const size_t n = (size_t)ht->n_cs * (size_t)ht->n_z;
    const double x = dt * 2.0 * ht->G_b / (p->rho * p->c_s * p->h);
    const int m = x > ht->x_sub ? (int)fmin(ceil(x / ht->x_sub), 1e6) : 1;
    for (int i = 0; i < ht->n_cs; i++) ht->loss[i] = 0.0;
    for (int k = 0; k < m; k++) {
        int rc = cn_once(ht, dt / m, H, restart && k == 0, k ? ht->T : ht->T_n, ht->T);
        if (rc != LCE_OK) return rc;
    }
    double chk = 0.0;
    for (size_t k = 0; k < n; k++) chk += ht->T[k];
    return isfinite(chk) ? LCE_OK : LCE_ENAN;
}

int lce_heat_step(lce_heat *ht, double dt, const double *H, const double *H1, int restart)
{
    if (!(dt > 0.0) || !isfinite(dt)) return LCE_EARG;
    /* time from the last source jump to the end of this step */
    ht->since_jump_cur = (restart ? 0.0 : ht->since_jump) + dt;
    ht->qs_step = ht->lumped && (ht->p->heat_model == LCE_HEAT_LUMPED ||
                                 ht->since_jump_cur >= QS_SETTLE * ht->t_diff);
    return ht->qs_step ? step_qs(ht, dt, H, H1 ? H1 : H) : step_cn(ht, dt, H, restart);
}

void lce_heat_set_substep(lce_heat *ht, double x_sub)
{
    ht->x_sub = x_sub > 0.0 ? x_sub : INFINITY;
}

void lce_heat_accept(lce_heat *ht)
{
    memcpy(ht->T_n, ht->T, (size_t)ht->n_cs * (size_t)ht->n_z * sizeof(double));
    ht->since_jump = ht->since_jump_cur;
    if (ht->qs_step) ht->n_acc_qs++;
    else ht->n_acc_cn++;
}

int lce_heat_describe(const lce_heat *ht, char *buf, size_t len)
{
    if (!ht->lumped) return snprintf(buf, len, "crank-nicolson");
    if (ht->p->heat_model == LCE_HEAT_LUMPED) return snprintf(buf, len, "two-scale");
    return snprintf(buf, len, "two-scale (%ld steps) + crank-nicolson within %g t_diff of a source jump (%ld steps)",
                    ht->n_acc_qs, QS_SETTLE, ht->n_acc_cn);
}

/* The thermal spontaneous curvature's n_z error.  The finite volumes are second order for
 * a source that varies within a layer: measured (tests/nz_error.sh, bend with effects =
 * thermal, h = 10..200 um, n_z = 4..48) 0.83 (1 + 0.15 dz/d)/n_z^2 of its largest value,
 * every point within 25 %.  Its scale is the quasi-steady curvature at n_c = 0 under J with
 * insulated faces (Bi << 1), kappa_th0 = 12 C_th/(k_a h^3) |int w H dz|, w = z^3/6 - h^2 z/8
 * (w' = 0 at the faces), H = zeta J e^{-(h/2 - z)/d}: 0.052 /m for bend, 0.29 /m at
 * h = 200 um.  A free tip moves by kappa L^2/2, so the n_z error is ~e kappa_th0 L/2 of L. */
double lce_heat_kappa_th0(const lce_params *p)
{
    const int n = 64;                      /* Simpson: the integrand is smooth */
    const double h = p->h, dz = h / n;
    double s = 0.0;
    for (int i = 0; i <= n; i++) {
        double z = -0.5 * h + i * dz, wz = z * z * z / 6.0 - h * h * z / 8.0;
        double f = wz * p->zeta * p->J * exp((z - 0.5 * h) / p->d);
        s += f * (i == 0 || i == n ? 1.0 : (i % 2) ? 4.0 : 2.0);
    }
    return 12.0 * p->C_th / (p->k_a * h * h * h) * fabs(s * dz / 3.0);
}

double lce_heat_nz_tip_error(const lce_params *p, int n_z)
{
    if (p->effects == LCE_FX_CHEMICAL) return 0.0;
    const double e = 0.83 * (1.0 + 0.15 * p->h / (p->d * n_z)) / ((double)n_z * n_z);
    return e * lce_heat_kappa_th0(p) * 0.5 * p->L;
}

void lce_heat_warnings(const lce_heat *ht, lce_warnings *w)
{
    const lce_params *p = ht->p;
    const double et = lce_heat_nz_tip_error(p, p->n_z);
    if (p->n_z == 1 && p->effects == LCE_FX_THERMAL)
        lce_warn_add(w, "n_z = 1: one layer has no through-thickness gradient, so no thermal "
                        "spontaneous curvature at all; set n_z >= 4");
    else if (p->n_z > 1 && et > 1e-4) {
        int need = p->n_z;
        while (need < 10000 && 2.0 * lce_heat_nz_tip_error(p, need) > 1e-4) need++;
        lce_warn_add(w, "n_z = %d is coarse for the thermal spontaneous curvature (up to %.2g 1/m): "
                        "it converges at second order, expect up to ~%.0e of it, ~%.0e L on a free "
                        "tip; set n_z >= %d", p->n_z, lce_heat_kappa_th0(p),
                     0.83 * (1.0 + 0.15 * p->h / (p->d * p->n_z)) / ((double)p->n_z * p->n_z), et, need);
    }
    if (p->heat_model != LCE_HEAT_LUMPED) return;
    if (ht->lag > QS_LAG_MAX)
        lce_warn_add(w, "heat_model = lumped: the quasi-steady profile lags the source by t_diff "
                        "Gamma J/pi^2 = %.2g of the thermal curvature (auto takes it only below "
                        "%g); set heat_model = auto or cn", ht->lag, QS_LAG_MAX);
    if (ht->Bi > QS_BI_MAX)
        lce_warn_add(w, "heat_model = lumped: Biot number h_c h/k_a = %.2g > %g, the slow mode "
                        "is not near-uniform; set heat_model = auto or cn", ht->Bi, QS_BI_MAX);
    if (p->inertia)
        lce_warn_add(w, "heat_model = lumped with inertia = on: the light at a section changes "
                        "at the vibration frequency, which the quasi-steady profile does not "
                        "follow; set heat_model = auto or cn");
}

void lce_heat_state(lce_heat *ht, lce_state *st)
{
    const size_t n = (size_t)ht->n_cs * (size_t)ht->n_z, nz = (size_t)ht->n_z;
    LCE_STATE_D(st, "heat.T_n", ht->T_n, n);
    LCE_STATE_D(st, "heat.T", ht->T, n);
    LCE_STATE_D(st, "heat.loss", ht->loss, ht->n_cs);
    LCE_STATE_I(st, "heat.qs_step", &ht->qs_step, 1);
    LCE_STATE_D(st, "heat.since_jump", &ht->since_jump, 1);
    LCE_STATE_D(st, "heat.since_jump_cur", &ht->since_jump_cur, 1);
    /* the two cached factorizations: which dt they belong to decides a refactor */
    LCE_STATE_D(st, "heat.A.d", ht->A->d, nz);
    LCE_STATE_D(st, "heat.A.e", ht->A->e, nz - 1);
    LCE_STATE_I(st, "heat.A.factored", &ht->A->factored, 1);
    LCE_STATE_D(st, "heat.dt_factored", &ht->dt_factored, 1);
    LCE_STATE_D(st, "heat.A2.d", ht->A2->d, nz);
    LCE_STATE_D(st, "heat.A2.e", ht->A2->e, nz - 1);
    LCE_STATE_I(st, "heat.A2.factored", &ht->A2->factored, 1);
    LCE_STATE_D(st, "heat.dt_factored2", &ht->dt_factored2, 1);
    LCE_STATE_I(st, "heat.slot_last", &ht->slot_last, 1);
    LCE_STATE_L(st, "heat.n_factor", &ht->n_factor, 1);
    LCE_STATE_L(st, "heat.n_acc_qs", &ht->n_acc_qs, 1);
    LCE_STATE_L(st, "heat.n_acc_cn", &ht->n_acc_cn, 1);
}

void lce_heat_operator(const lce_params *p, int n_z, double *d, double *e, double *bw)
{
    /* the matrix of factor_M without rho c_s/delta, the weights of build_rhs */
    const double dz = p->h / n_z;
    const double G_b = p->h_c > 0.0 ? 1.0 / (dz / (2.0 * p->k_a) + 1.0 / p->h_c) : 0.0;
    const double gi = p->k_a / (dz * dz), gb = G_b / dz, w = 1.0 - G_b * dz / (6.0 * p->k_a);
    for (int j = 0; j < n_z; j++) {
        const double gl = (j == 0) ? gb : gi, gr = (j == n_z - 1) ? gb : gi;
        d[j] = gl + gr;
        if (j < n_z - 1) e[j] = -gi;
        bw[j] = n_z == 1 ? 2.0 * w - 1.0 : (j == 0 || j == n_z - 1) ? w : 1.0;
    }
}
