/* cycle_krylov.c -- Newton-Krylov on (x, T) and the Floquet multipliers by Arnoldi
 * (cycle.h; docs/cycle.md).
 *
 * Newton step on F(z, T) = (P(z, T) - z, c0 . (z - z0)) = 0, z the scaled state:
 *     [ M - I   b ] [dz]     [ P - z        ]
 *     [ c0^T    0 ] [dT'] = -[ c0 . (z - z0) ],   M = dP/dz, b = T dP/dT, dT' = dT / T,
 * by GMRES (no restart; Givens rotations) whose products M v are forward differences of
 * the period map, (P(z + h v) - P(z)) / h with h |v|_inf = fd_eps (the state is scaled by
 * each array's largest magnitude, so fd_eps is a relative perturbation): one map each.
 * The step is halved (up to 3 times) when the residual grew more than twofold.
 * Multipliers: m Arnoldi steps on M from a fixed pseudo-random start (modified
 * Gram-Schmidt, twice), the Ritz values of the m x m Hessenberg matrix by dgeev.
 */
#include "cycle_impl.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "lce_error.h"

#define STEP_MAX 0.5
#define TRIVIAL_MAX 0.02   /* |mu_trivial - 1| above this: the multipliers are not trusted */
#define MU_CHECK 0.01   /* the two difference steps' largest multipliers may differ by this */
#define RING 0.2   /* multipliers within this of -1 are the step's ringing (rho_inf = 1) */

static double dot(const double *a, const double *b, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) s += a[i] * b[i];
    return s;
}

static double amax(const double *a, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; i++) m = fmax(m, fabs(a[i]));
    return m;
}

int cyc_jvp(lce_cycle *c, lce_split *s, const double *z, double T, const double *Pz0, const double *v, double *y)
{
    const int n = c->n;
    const double vm = amax(v, n);
    if (vm == 0.0) {
        memset(y, 0, (size_t)n * sizeof *y);
        return LCE_OK;
    }
    const double h = c->o.fd_eps / vm;
    for (int i = 0; i < n; i++) c->t1[i] = z[i] + h * v[i];
    int rc = cyc_map_on(c, s, c->t1, T, c->t2, NULL, NULL, 1);
    if (rc != LCE_OK) return rc;
    for (int i = 0; i < n; i++) y[i] = (c->t2[i] - Pz0[i]) / h;
    return LCE_OK;
}

int cyc_gmres(lce_cycle *c, int nb, cyc_op op, void *ctx, const double *rhs, double *w, double eta, int maxit,
              int *its, double *relres)
{
    const int m = maxit < c->km ? maxit : c->km;
    double *V = c->kv, *H = c->kh, *cs = H + (size_t)(m + 1) * m, *sn = cs + m, *g = sn + m, *yv = g + m + 1;
    const size_t ld = (size_t)nb;
    memset(w, 0, (size_t)nb * sizeof *w);
    *its = 0;
    *relres = 0.0;
    const double beta = sqrt(dot(rhs, rhs, nb));
    if (beta == 0.0) return LCE_OK;
    for (int i = 0; i < nb; i++) V[i] = rhs[i] / beta;
    memset(g, 0, (size_t)(m + 1) * sizeof *g);
    g[0] = beta;
    int k = 0;
    double rr = 1.0;
    for (int j = 0; j < m; j++) {
        double *vj = V + (size_t)j * ld, *vn = V + (size_t)(j + 1) * ld, *hj = H + (size_t)j * (m + 1);
        int rc = op(c, ctx, vj, vn);
        (*its)++;
        if (rc != LCE_OK) return rc;
        memset(hj, 0, (size_t)(m + 1) * sizeof *hj);
        for (int pass = 0; pass < 2; pass++)
            for (int i = 0; i <= j; i++) {
                const double *vi = V + (size_t)i * ld;
                double hij = dot(vn, vi, nb);
                hj[i] += hij;
                for (int q = 0; q < nb; q++) vn[q] -= hij * vi[q];
            }
        double hn = sqrt(dot(vn, vn, nb));
        hj[j + 1] = hn;
        if (hn > 0.0)
            for (int q = 0; q < nb; q++) vn[q] /= hn;
        for (int i = 0; i < j; i++) {   /* the earlier rotations */
            double a = cs[i] * hj[i] + sn[i] * hj[i + 1];
            hj[i + 1] = -sn[i] * hj[i] + cs[i] * hj[i + 1];
            hj[i] = a;
        }
        double den = hypot(hj[j], hj[j + 1]);
        cs[j] = den > 0.0 ? hj[j] / den : 1.0;
        sn[j] = den > 0.0 ? hj[j + 1] / den : 0.0;
        hj[j] = den;
        hj[j + 1] = 0.0;
        g[j + 1] = -sn[j] * g[j];
        g[j] = cs[j] * g[j];
        k = j + 1;
        rr = fabs(g[j + 1]) / beta;
        if (rr <= eta || hn == 0.0) break;
    }
    for (int i = k - 1; i >= 0; i--) {   /* back substitution */
        double s = g[i];
        for (int q = i + 1; q < k; q++) s -= H[(size_t)q * (m + 1) + i] * yv[q];
        yv[i] = H[(size_t)i * (m + 1) + i] != 0.0 ? s / H[(size_t)i * (m + 1) + i] : 0.0;
    }
    for (int i = 0; i < k; i++) {
        const double *vi = V + (size_t)i * ld;
        for (int q = 0; q < nb; q++) w[q] += yv[i] * vi[q];
    }
    *relres = rr;
    return LCE_OK;
}

/* ---- Newton on (z, T) --------------------------------------------------------------- */

/* the bordered operator at (c->z, c->T): x = (dz, dT/T) */
static int newton_op(lce_cycle *c, void *ctx, const double *x, double *y)
{
    (void)ctx;
    const int n = c->n;
    int rc = cyc_jvp(c, c->s, c->z, c->T, c->Pz, x, y);
    if (rc != LCE_OK) return rc;
    for (int i = 0; i < n; i++) y[i] += -x[i] + c->b[i] * x[n];
    y[n] = dot(c->c0, x, n);
    return LCE_OK;
}

/* P(z, T) and the residual r = P - z, r[n] the phase; its max-norm */
static int residual(lce_cycle *c, double *res)
{
    const int n = c->n;
    int rc = cyc_map_on(c, c->s, c->z, c->T, c->Pz, NULL, NULL, 1);
    if (rc != LCE_OK) return rc;
    cyc_carry(c);   /* the next maps start with this period's carried arrays */
    rc = cyc_map_on(c, c->s, c->z, c->T, c->Pz, NULL, NULL, 1);
    if (rc != LCE_OK) return rc;
    for (int i = 0; i < n; i++) c->r[i] = c->Pz[i] - c->z[i];
    for (int i = 0; i < n; i++) c->t2[i] = c->z[i] - c->z0[i];
    c->r[n] = dot(c->c0, c->t2, n);
    *res = fmax(amax(c->r, n), fabs(c->r[n]));
    return LCE_OK;
}

int cyc_newton(lce_cycle *c, char *err, size_t errlen)
{
    const int n = c->n;
    int rc;
    /* the flow at the phase reference: one step from z0 */
    if ((rc = cyc_map_on(c, c->s, c->z0, c->T, NULL, c->c0, NULL, 1)) != LCE_OK) goto failed;
    for (int i = 0; i < n; i++) c->c0[i] -= c->z0[i];
    double cn = sqrt(dot(c->c0, c->c0, n));
    if (!(cn > 0.0)) {
        lce_errmsg(err, errlen, "cycle: the start does not move; no cycle to follow");
        return LCE_ENEWTON;
    }
    for (int i = 0; i < n; i++) c->c0[i] /= cn;
    double res, res_prev = INFINITY, first = NAN;
    double *zold = c->zbest, Told = c->T;
    int halvings = 0, it;
    for (it = 0;; it++) {
        if ((rc = residual(c, &res)) != LCE_OK) goto failed;
        if (it == 0) first = res;
        if (res > 2.0 * res_prev && halvings < 3 && it > 0) {   /* halve the last step */
            for (int i = 0; i < n; i++) c->z[i] = 0.5 * (c->z[i] + zold[i]);
            c->T = 0.5 * (c->T + Told);
            halvings++;
            it--;
            continue;
        }
        halvings = 0;
        c->res.residual = res;
        c->res.newton_iters = it;
        if (res <= c->o.tol) break;
        if (it >= c->o.newton_max || !isfinite(res)) {
            lce_errmsg(err, errlen,
                       "cycle: Newton %s: scaled residual %.3g after %d steps (from %.3g), tolerance %.3g; "
                       "start closer to the cycle: a longer warm-up time run (--warm S, e.g. 25)",
                       res > first ? "diverged" : "did not converge", res, it, first, c->o.tol);
            return LCE_ENEWTON;
        }
        res_prev = res;
        /* dP/dT by a difference in T */
        const double dTr = 1e-6;
        if ((rc = cyc_map_on(c, c->s, c->z, c->T * (1.0 + dTr), c->b, NULL, NULL, 1)) != LCE_OK) goto failed;
        for (int i = 0; i < n; i++) c->b[i] = (c->b[i] - c->Pz[i]) / dTr;
        for (int i = 0; i <= n; i++) c->w[i] = -c->r[i];
        for (int i = 0; i <= n; i++) c->r[i] = c->w[i];   /* the right side (t1, t2: the products') */
        int its;
        double rel;
        const double eta = fmax(1e-4, fmin(1e-2, 0.1 * c->o.tol / fmax(res, 1e-300)));
        rc = cyc_gmres(c, n + 1, newton_op, NULL, c->r, c->w, eta, c->o.krylov_max, &its, &rel);
        if (rc != LCE_OK) goto failed;
        c->res.krylov += its;
        memcpy(zold, c->z, (size_t)n * sizeof *zold);
        Told = c->T;
        /* damped: no scaled component moves by more than STEP_MAX of its array's scale,
         * the period by at most 20 % (far from the cycle the linearization overshoots) */
        const double lam = fmin(1.0, STEP_MAX / fmax(amax(c->w, n), 1e-300));
        double dT = lam * c->w[n];
        if (fabs(dT) > 0.2) dT = dT > 0 ? 0.2 : -0.2;
        for (int i = 0; i < n; i++) c->z[i] += lam * c->w[i];
        c->T *= 1.0 + dT;
    }
    for (int i = 0; i < n; i++) c->t2[i] = c->z[i] - c->z0[i];
    c->res.phase = dot(c->c0, c->t2, n) / fmax(sqrt(dot(c->z, c->z, n)), 1e-300);
    return LCE_OK;
failed:
    lce_errmsg(err, errlen, "cycle: a period map failed (%s) during Newton; a smaller dt or the scene's own "
               "start may help", lce_strerror(rc));
    return rc;
}

int lce_cycle_solve(lce_cycle *c, char *err, size_t errlen)
{
    if (!c->have_start) {
        lce_errmsg(err, errlen, "cycle: no start (lce_cycle_warm or lce_cycle_start_state first)");
        return LCE_EARG;
    }
    memset(&c->res, 0, sizeof c->res);
    double amp_min = c->o.amp_min > 0.0 ? c->o.amp_min : fmax(1e-9, 1e-3 * c->amp_start);
    if (!(c->amp_start > 1e-9)) {
        lce_errmsg(err, errlen, "cycle: the start decayed to the equilibrium (tip half range %.3g m over the warm-up's "
                   "last half period): no cycle here; raise the driving key (J) past its critical value "
                   "(lcebeam stability --find)", c->amp_start);
        return LCE_ENEWTON;
    }
    int rc = cyc_newton(c, err, errlen);
    if (rc != LCE_OK) return rc;
    if ((rc = cyc_figures(c)) != LCE_OK) return rc;
    if (!(c->tip_amp > amp_min)) {
        lce_errmsg(err, errlen, "cycle: Newton converged to the equilibrium (tip half range %.3g m, the start's %.3g m): "
                   "no cycle here; raise the driving key (J) past its critical value (lcebeam stability "
                   "--find)", c->tip_amp, c->amp_start);
        return LCE_ENEWTON;
    }
    c->solved = 1;
    return LCE_OK;
}

/* ---- multipliers -------------------------------------------------------------------- */

/* The full state's period map about the orbit: the start x* (the template with the
 * solved unknowns, buf6) and its image (base, full vector) -- the products perturb every
 * unknown and carried double, so they are the program's map's own, not the Newton
 * operator's (whose carried part is frozen). */
static void full_get(const lce_cycle *c, const unsigned char *buf, double *y)
{
    for (int i = 0; i < c->nf; i++) y[i] = *(const double *)(const void *)(buf + c->foff[i]) / c->fscale[i];
}

static int full_map(lce_cycle *c, const double *v, double h, double *y)
{
    memcpy(c->buf, c->buf6, c->tot);
    if (v)
        for (int i = 0; i < c->nf; i++) *(double *)(void *)(c->buf + c->foff[i]) += h * v[i] * c->fscale[i];
    int rc = cyc_restore(c, c->s, c->buf);
    if (rc != LCE_OK) return rc;
    const double dt = c->T / c->N;
    c->maps++;
    for (int k = 0; k < c->N; k++) {
        if ((rc = lce_split_step(c->s, dt, 0)) != LCE_OK) return rc;
        lce_split_accept(c->s, dt);
    }
    if ((rc = cyc_save(c, c->s, c->buf)) != LCE_OK) return rc;
    full_get(c, c->buf, y);
    return LCE_OK;
}

static int full_jvp(lce_cycle *c, const double *base, const double *v, double *y)
{
    const double h = c->o.fd_eps / fmax(amax(v, c->nf), 1e-300);
    int rc = full_map(c, v, h, y);
    if (rc != LCE_OK) return rc;
    for (int i = 0; i < c->nf; i++) y[i] = (y[i] - base[i]) / h;
    return LCE_OK;
}

int cyc_arnoldi(lce_cycle *c, char *err, size_t errlen)
{
    const int nf = c->nf, m = c->o.arnoldi < c->km ? c->o.arnoldi : c->km;
    lce_cycle_result *R = &c->res;
    R->n_mu = 0;
    if (m < 2) return LCE_OK;
    /* x*: the template with the solved unknowns, and the step sizes of its period */
    memcpy(c->buf6, c->tpl, c->tot);
    for (int j = 0; j < c->n; j++) *(double *)(void *)(c->buf6 + c->uoff[j]) = c->z[j] * c->scale[j];
    double *V = c->kv, *H = c->kh, *base = c->r, *fl = c->w, *y = c->b;
    const size_t ld = (size_t)nf + 2;
    int rc = full_map(c, NULL, 0.0, base);
    if (rc != LCE_OK) return rc;
    /* the flow: the full state one step along the orbit, minus x*; |M f - f| / |f| */
    {
        int rs = cyc_restore(c, c->s, c->buf6);
        if (rs != LCE_OK) return rs;
        const double dt = c->T / c->N;
        if ((rc = lce_split_step(c->s, dt, 0)) != LCE_OK) return rc;
        lce_split_accept(c->s, dt);
        if ((rc = cyc_save(c, c->s, c->buf)) != LCE_OK) return rc;
        full_get(c, c->buf, fl);
        full_get(c, c->buf6, y);
        for (int i = 0; i < nf; i++) fl[i] -= y[i];
    }
    if ((rc = full_jvp(c, base, fl, y)) != LCE_OK) return rc;
    double num = 0.0, den = 0.0;
    double fy = 0.0;
    for (int i = 0; i < nf; i++) {   /* on the primary state (the unknowns) */
        if (c->cmask[c->foff[i] / sizeof(double)]) continue;
        num += (y[i] - fl[i]) * (y[i] - fl[i]);
        den += fl[i] * fl[i];
        fy += fl[i] * y[i];
    }
    R->flow_err = den > 0.0 ? sqrt(num / den) : NAN;
    /* the trivial multiplier: the Rayleigh quotient on the flow; the others from Arnoldi
     * on the complement of the flow (Schur deflation: in a basis [u, Q], u the unit flow,
     * M = [mu_1 *; 0 Q'MQ], so Q'MQ holds exactly the other multipliers) */
    const double ff = dot(fl, fl, nf), mu1 = den > 0.0 ? fy / den : NAN;
    for (int i = 0; i < nf; i++) fl[i] /= sqrt(ff);
    /* Arnoldi from a consistent start: the image of a pseudo-random primary perturbation */
    unsigned long long sd = 88172645463325252ULL;
    memset(V, 0, (size_t)nf * sizeof *V);
    for (int i = 0; i < c->n; i++) {
        sd ^= sd << 13; sd ^= sd >> 7; sd ^= sd << 17;
        V[i] = (double)(sd >> 11) / 9007199254740992.0 - 0.5;
    }
    if ((rc = full_jvp(c, base, V, y)) != LCE_OK) return rc;
    for (int pass = 0; pass < 2; pass++) {
        double a = dot(y, fl, nf);
        for (int i = 0; i < nf; i++) y[i] -= a * fl[i];
    }
    double nv = sqrt(dot(y, y, nf));
    for (int i = 0; i < nf; i++) V[i] = y[i] / nv;
    memset(H, 0, (size_t)(m + 1) * m * sizeof *H);
    int k = m;
    for (int j = 0; j < m; j++) {
        double *vj = V + (size_t)j * ld, *vn = V + (size_t)(j + 1) * ld;
        if ((rc = full_jvp(c, base, vj, vn)) != LCE_OK) return rc;
        for (int pass = 0; pass < 2; pass++) {
            double a = dot(vn, fl, nf);
            for (int q = 0; q < nf; q++) vn[q] -= a * fl[q];
            for (int i = 0; i <= j; i++) {
                const double *vi = V + (size_t)i * ld;
                double hh = dot(vn, vi, nf);
                H[(size_t)j * (m + 1) + i] += hh;
                for (int q = 0; q < nf; q++) vn[q] -= hh * vi[q];
            }
        }
        double hn = sqrt(dot(vn, vn, nf));
        H[(size_t)j * (m + 1) + j + 1] = hn;
        if (!(hn > 1e-14)) { k = j + 1; break; }
        for (int q = 0; q < nf; q++) vn[q] /= hn;
    }
    /* Ritz values: dgeev on the k x k leading block (column-major, leading dim m + 1) */
    double *A = H + (size_t)(m + 1) * m, *wr = A + (size_t)k * k, *wi = wr + k, *work = wi + k;
    for (int j = 0; j < k; j++)
        for (int i = 0; i < k; i++) A[(size_t)j * k + i] = H[(size_t)j * (m + 1) + i];
    double one = 0.0;
    int info = LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'N', 'N', k, A, k, wr, wi, &one, 1, &one, 1, work, 4 * k);
    if (info != 0) {
        lce_errmsg(err, errlen, "cycle: dgeev failed on the Arnoldi matrix (info %d)", info);
        return LCE_ELAPACK;
    }
    /* sort by modulus, descending (insertion; k <= km) */
    for (int i = 1; i < k; i++)
        for (int j = i; j > 0 && hypot(wr[j], wi[j]) > hypot(wr[j - 1], wi[j - 1]); j--) {
            double t = wr[j]; wr[j] = wr[j - 1]; wr[j - 1] = t;
            t = wi[j]; wi[j] = wi[j - 1]; wi[j - 1] = t;
        }
    R->n_mu = k + 1 < LCE_CYCLE_NMU ? k + 1 : LCE_CYCLE_NMU;
    R->mu_re[0] = mu1;
    R->mu_im[0] = 0.0;
    for (int i = 1; i < R->n_mu; i++) {
        R->mu_re[i] = wr[i - 1];
        R->mu_im[i] = wi[i - 1];
    }
    const int it = 0;
    R->i_trivial = 0;
    R->trivial_err = fabs(mu1 - 1.0);
    /* the energy-conserving step's ringing: factor -1 a step, so near -1 a period (N odd);
     * not the model's (it does not move the angles): counted, not judged */
    R->mu_max = 0.0;
    R->n_ringing = 0;
    for (int i = 0; i < R->n_mu; i++) {
        if (i == it) continue;
        if (c->ringing && hypot(R->mu_re[i] + 1.0, R->mu_im[i]) < RING) {
            R->n_ringing++;
            continue;
        }
        R->mu_max = fmax(R->mu_max, hypot(R->mu_re[i], R->mu_im[i]));
    }
    /* judged only when the trivial multiplier checks (the extraction's own test) */
    R->stable = R->trivial_err > TRIVIAL_MAX ? -1 : R->mu_max < 1.0;
    return LCE_OK;
}

int lce_cycle_floquet(lce_cycle *c, char *err, size_t errlen)
{
    if (!c->solved) {
        lce_errmsg(err, errlen, "cycle: no solved orbit");
        return LCE_EARG;
    }
    /* twice, the second with a tenth of the difference step: the products' linearity is
     * the extraction's check (a kink of the light crossed, a product that is not the
     * map's derivative); disagreeing by more than 0.01 leaves the stability undetermined */
    int rc = cyc_arnoldi(c, err, errlen);
    if (rc != LCE_OK) return rc;
    const lce_cycle_result first = c->res;
    const double eps = c->o.fd_eps;
    c->o.fd_eps = 0.1 * eps;
    rc = cyc_arnoldi(c, err, errlen);
    c->o.fd_eps = eps;
    if (rc != LCE_OK) return rc;
    const double again = c->res.mu_max;
    c->res = first;
    c->res.mu_check = fabs(again - first.mu_max);
    if (c->res.mu_check > MU_CHECK * fmax(1.0, first.mu_max)) c->res.stable = -1;
    return LCE_OK;
}
