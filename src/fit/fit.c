/* fit.c -- bounded Levenberg-Marquardt in scaled parameters, the noise, the covariance
 * (fit.h; method and checks: docs/fit.md).
 *
 * x_k = ln v_k for a key whose range keeps it positive (lo >= 0 and the start > 0), else
 * v_k / |start_k|; bounds: the key table's range in x.  Residuals r = w (model - data),
 * w = 1/sigma; chi2 = r.r; J = dr/dx by finite differences of runs (each a whole run of
 * the scene at the data's times, lce_split_run_at).  A step solves
 * (J^T J + lambda diag(J^T J)) dx = -J^T r over the keys not held at a bound, capped at
 * |dx| <= 1 in x, clipped into the box; accepted when chi2 falls (lambda / 5), else
 * lambda x 10.  The run's error eps = tol (rtol when tol = 0) fixes the difference
 * steps: forward h = sqrt(eps) while iterating (error ~h of the derivative; only the
 * path depends on it), central h = eps^(1/3) at the answer (truncation ~h^2, noise
 * eps/h balanced), from which the covariance comes.
 */
#include "fit_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"
#include "split.h"

#define MAXSTEP 2.0   /* in x, a step */

typedef struct {
    fit_model m;
    lce_params base;            /* the scene, discretization frozen */
    const lce_fit_data *d;
    int K, NH, N;
    int logs[LCE_FIT_MAXKEY];
    double scale[LCE_FIT_MAXKEY], lo[LCE_FIT_MAXKEY], hi[LCE_FIT_MAXKEY];
    double vlo[LCE_FIT_MAXKEY], vhi[LCE_FIT_MAXKEY];
    double eps, h_fwd, h_cen, h_J;   /* h_J: the step of the Jacobian held */
    double *w;                  /* [nrow * ncol] 1/sigma */
    double *rows0, *rowsT;      /* [nrow * NH] at x, at a trial point */
    double *rowsP;              /* [2K * nrow * NH] the Jacobian's points */
    double *dall;               /* [nrow * NH * K] d(row value)/dx */
    double *d2;                 /* [nrow * NH * K] f(x+h) - 2 f(x) + f(x-h) of the central Jacobian */
    double *J, *r, *rT;         /* [N * K], [N], [N] */
    double vbuf[2 * LCE_FIT_MAXKEY * LCE_FIT_MAXKEY];
    int rcb[2 * LCE_FIT_MAXKEY];
    int runs, budget, jobs, iters;
} lm;

static double x_to_v(const lm *L, int k, double x)
{
    double v = L->logs[k] ? exp(x) : x * L->scale[k];
    return fmin(fmax(v, L->vlo[k]), L->vhi[k]);
}

/* r = w (model - data) of the observations; chi2. */
static double resid(const lm *L, const double *rows, double *r)
{
    const lce_fit_data *d = L->d;
    double chi2 = 0.0;
    int o = 0;
    for (int i = 0; i < d->nrow; i++)
        for (int c = 0; c < d->ncol; c++) {
            double y = d->y[(size_t)i * d->ncol + c];
            if (isnan(y)) continue;
            double e = L->w[(size_t)i * d->ncol + c] * (rows[(size_t)i * L->NH + d->col[c]] - y);
            r[o++] = e;
            chi2 += e * e;
        }
    return isfinite(chi2) ? chi2 : INFINITY;
}

/* One run at x into rows; chi2 into *chi2 (INFINITY when the run fails). */
static int eval_at(lm *L, const double *x, double *rows, double *r, double *chi2)
{
    double v[LCE_FIT_MAXKEY];
    for (int k = 0; k < L->K; k++) v[k] = x_to_v(L, k, x[k]);
    int rc = fit_eval(&L->m, 1, v, rows, L->rcb, 1);
    L->runs++;
    *chi2 = rc == LCE_OK ? resid(L, rows, r) : INFINITY;
    return rc;
}

/* The weighted Jacobian of the observations from dall. */
static void weigh(lm *L)
{
    const lce_fit_data *d = L->d;
    int o = 0;
    for (int i = 0; i < d->nrow; i++)
        for (int c = 0; c < d->ncol; c++) {
            if (isnan(d->y[(size_t)i * d->ncol + c])) continue;
            double w = L->w[(size_t)i * d->ncol + c];
            for (int k = 0; k < L->K; k++)
                L->J[(size_t)o * L->K + k] = w * L->dall[((size_t)i * L->NH + d->col[c]) * L->K + k];
            o++;
        }
}

/* dall and J at x by differences of step h: forward (K runs) or central (2K), in
 * parallel.  A point beyond a bound is taken on the other side. */
static int jacobian(lm *L, const double *x, double h, int central)
{
    const int K = L->K, npt = central ? 2 * K : K;
    const size_t per = (size_t)L->d->nrow * (size_t)L->NH;
    double hp[LCE_FIT_MAXKEY], hm[LCE_FIT_MAXKEY];
    for (int k = 0; k < K; k++) {
        hp[k] = x[k] + h <= L->hi[k] ? h : 0.0;
        hm[k] = central || hp[k] == 0.0 ? (x[k] - h >= L->lo[k] ? h : 0.0) : 0.0;
        if (central && hp[k] == 0.0 && hm[k] == 0.0) hp[k] = 0.5 * (L->hi[k] - x[k]);
    }
    for (int p = 0; p < npt; p++) {
        int k = p % K;
        double off = p >= K ? -hm[k] : central ? hp[k] : (hp[k] > 0 ? hp[k] : -hm[k]);
        for (int j = 0; j < K; j++) L->vbuf[p * K + j] = x_to_v(L, j, x[j] + (j == k ? off : 0.0));
    }
    int rc = fit_eval(&L->m, npt, L->vbuf, L->rowsP, L->rcb, L->jobs);
    L->runs += npt;
    if (rc != LCE_OK) return rc;
    for (int k = 0; k < K; k++) {
        const double *fp = L->rowsP + (size_t)k * per, *fm = L->rows0;
        double span = hp[k] > 0 ? hp[k] : -hm[k];   /* forward: f(x + span) - f(x) */
        if (central) {                              /* f(x + hp) - f(x - hm), a side at a bound: f(x) */
            if (hp[k] == 0.0) fp = L->rows0;
            if (hm[k] > 0) fm = L->rowsP + (size_t)(K + k) * per;
            span = hp[k] + hm[k];
        }
        for (size_t i = 0; i < per; i++) L->dall[i * K + k] = span > 0 ? (fp[i] - fm[i]) / span : 0.0;
        if (central)
            for (size_t i = 0; i < per; i++) L->d2[i * K + k] = fp[i] - 2.0 * L->rows0[i] + fm[i];
    }
    L->h_J = h;
    weigh(L);
    return LCE_OK;
}

/* The Jacobian's own error, from the central Jacobian's second differences d2 = h^2 f''
 * (+ the runs' noise): its truncation error h^2 f'''/6 is d2/6 where the third
 * derivative in x is of the second's size (exact for v -> e^x, the dependence of a
 * linear response on a log key).  Per history column, noise[h] = sqrt(sum_k mean_t
 * d2^2) / 6; along any direction of x the weighted Jacobian of the observations is
 * wrong by about sqrt(sum_obs,k (w d2 / 6)^2) (Weyl: no singular value moves more).
 * The runs' own noise is far below (docs/fit.md: ~1e-15 of the column in bend). */
static double jac_floor(const lm *L, double *noise)
{
    const lce_fit_data *d = L->d;
    const int K = L->K;
    const double h2 = 6.0;
    for (int h = 0; h < L->NH; h++) {
        double s = 0.0;
        for (int i = 0; i < d->nrow; i++)
            for (int k = 0; k < K; k++) {
                double e = L->d2[((size_t)i * L->NH + h) * K + k];
                s += isfinite(e) ? e * e : 0.0;
            }
        noise[h] = sqrt(s / d->nrow) / h2;
    }
    double s = 0.0;
    for (int i = 0; i < d->nrow; i++)
        for (int c = 0; c < d->ncol; c++) {
            if (isnan(d->y[(size_t)i * d->ncol + c])) continue;
            double w = L->w[(size_t)i * d->ncol + c];
            for (int k = 0; k < K; k++) {
                double e = w * L->d2[((size_t)i * L->NH + d->col[c]) * K + k] / h2;
                s += e * e;
            }
        }
    return sqrt(s);
}

/* A = J^T J, g = J^T r over the free keys (a key at a bound that the gradient pushes
 * out stays there). */
static void normal_eq(const lm *L, const double *x, double *A, double *g, int *fr)
{
    const int K = L->K;
    for (int a = 0; a < K; a++) {
        g[a] = 0.0;
        for (int b = 0; b < K; b++) A[a * K + b] = 0.0;
    }
    for (int o = 0; o < L->N; o++) {
        const double *j = L->J + (size_t)o * K;
        for (int a = 0; a < K; a++) {
            g[a] += j[a] * L->r[o];
            for (int b = 0; b < K; b++) A[a * K + b] += j[a] * j[b];
        }
    }
    for (int k = 0; k < K; k++) {
        double span = 1e-9 * fmax(1.0, fabs(x[k]));
        fr[k] = !((x[k] <= L->lo[k] + span && g[k] > 0) || (x[k] >= L->hi[k] - span && g[k] < 0));
    }
}

/* The chi2 decrease the Gauss-Newton step promises, g^T A^+ g over the free keys and the
 * directions above the floor. */
static double gn_decrease(const lm *L, const double *A, const double *g, const int *fr, double floor)
{
    const int K = L->K;
    double a[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY], ev[LCE_FIT_MAXKEY], vt[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY];
    for (int i = 0; i < K; i++)
        for (int j = 0; j < K; j++) a[i * K + j] = fr[i] && fr[j] ? A[i * K + j] : (i == j ? 1.0 : 0.0);
    fit_eig(K, a, ev, vt);
    double dec = 0.0;
    for (int i = 0; i < K; i++) {
        if (!(ev[i] > floor * floor) || !(ev[i] > 1e-20 * ev[0])) continue;
        double p = 0.0;
        for (int k = 0; k < K; k++) p += fr[k] ? vt[i * K + k] * g[k] : 0.0;
        dec += p * p / ev[i];
    }
    return dec;
}

/* (A + lambda diag A) dx = -g over the free keys, by Cholesky; capped; 0 if singular. */
static int lm_step(int K, const double *A, const double *g, const int *fr, double lambda, double *dx)
{
    double M[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY], b[LCE_FIT_MAXKEY];
    double dmax = 0.0;
    for (int k = 0; k < K; k++) dmax = fmax(dmax, A[k * K + k]);
    for (int i = 0; i < K; i++) {
        b[i] = fr[i] ? -g[i] : 0.0;
        for (int j = 0; j < K; j++) M[i * K + j] = fr[i] && fr[j] ? A[i * K + j] : (i == j ? 1.0 : 0.0);
        if (fr[i]) M[i * K + i] += lambda * fmax(A[i * K + i], 1e-12 * dmax);
    }
    for (int j = 0; j < K; j++) {   /* Cholesky M = L L^T in place (lower) */
        double s = M[j * K + j];
        for (int k = 0; k < j; k++) s -= M[j * K + k] * M[j * K + k];
        if (!(s > 0)) return 0;
        M[j * K + j] = sqrt(s);
        for (int i = j + 1; i < K; i++) {
            double t = M[i * K + j];
            for (int k = 0; k < j; k++) t -= M[i * K + k] * M[j * K + k];
            M[i * K + j] = t / M[j * K + j];
        }
    }
    for (int i = 0; i < K; i++) {
        double t = b[i];
        for (int k = 0; k < i; k++) t -= M[i * K + k] * b[k];
        b[i] = t / M[i * K + i];
    }
    for (int i = K - 1; i >= 0; i--) {
        double t = b[i];
        for (int k = i + 1; k < K; k++) t -= M[k * K + i] * b[k];
        b[i] = t / M[i * K + i];
    }
    /* each key moves at most MAXSTEP in x a step (a factor e^2 for a log key): a
     * weakly determined key's long Gauss-Newton step does not hold the others back */
    for (int k = 0; k < K; k++) dx[k] = fr[k] ? fmin(fmax(b[k], -MAXSTEP), MAXSTEP) : 0.0;
    return 1;
}

/* Iterate from x with Jacobians of step h (central or forward) until the Gauss-Newton
 * step promises less than LCE_FIT_DCHI2, the budget is spent (LCE_FIT_BUDGET) or no
 * damping lowers chi2 (LCE_FIT_STALLED).  The Jacobian held at the end is at x. */
static int lm_iterate(lm *L, double *x, double *chi2, double h, int central, int *status, double *lambda)
{
    const int K = L->K;
    for (;;) {
        if (L->runs + (central ? 2 * K : K) > L->budget) { *status = LCE_FIT_BUDGET; return LCE_OK; }
        int rc = jacobian(L, x, h, central);
        if (rc != LCE_OK) return rc;
        double A[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY], g[LCE_FIT_MAXKEY];
        int fr[LCE_FIT_MAXKEY];
        normal_eq(L, x, A, g, fr);
        if (gn_decrease(L, A, g, fr, 0.0) < LCE_FIT_DCHI2) return LCE_OK;
        int accepted = 0;
        for (int tries = 0; tries < 14 && !accepted; tries++) {
            double dx[LCE_FIT_MAXKEY], xt[LCE_FIT_MAXKEY], ct;
            if (!lm_step(K, A, g, fr, *lambda, dx)) { *lambda = fmax(10.0 * *lambda, 1e-4); continue; }
            int moved = 0;
            for (int k = 0; k < K; k++) {
                xt[k] = fmin(fmax(x[k] + dx[k], L->lo[k]), L->hi[k]);
                moved |= xt[k] != x[k];
            }
            if (!moved) break;
            if (L->runs + 1 > L->budget) { *status = LCE_FIT_BUDGET; return LCE_OK; }
            rc = eval_at(L, xt, L->rowsT, L->rT, &ct);
            if (rc == LCE_EINTR) return rc;
            if (ct < *chi2) {
                memcpy(x, xt, (size_t)K * sizeof *x);
                double *t = L->rows0; L->rows0 = L->rowsT; L->rowsT = t;
                t = L->r; L->r = L->rT; L->rT = t;
                *chi2 = ct;
                *lambda = fmax(*lambda / 5.0, 1e-9);
                accepted = 1;
            } else {
                *lambda = fmax(10.0 * *lambda, 1e-4);
            }
        }
        L->iters++;
        if (!accepted) { *status = LCE_FIT_STALLED; return LCE_OK; }
    }
}

/* The noise of each column without sigma from its residuals: s_c^2 = sum r^2 /
 * (n_c (1 - K/N)), so that the estimated columns' reduced chi2 is 1.  The largest
 * relative change of s_c. */
static double estimate_sigma(lm *L, double *sig)
{
    const lce_fit_data *d = L->d;
    double change = 0.0;
    for (int c = 0; c < d->ncol; c++) {
        if (d->has_sig[c]) continue;
        double s2 = 0.0, ymax = 0.0;
        int n = 0;
        for (int i = 0; i < d->nrow; i++) {
            double y = d->y[(size_t)i * d->ncol + c];
            if (isnan(y)) continue;
            double e = L->rows0[(size_t)i * L->NH + d->col[c]] - y;
            s2 += e * e;
            ymax = fmax(ymax, fabs(y));
            n++;
        }
        double s = sqrt(s2 / (n * (1.0 - (double)L->K / L->N)));
        /* data without noise fitted exactly: the rounding of the values, not zero */
        s = fmax(s, fmax(1e-15 * ymax, 1e-300));
        if (isfinite(sig[c]) && sig[c] > 0) change = fmax(change, fabs(s / sig[c] - 1.0));
        else change = INFINITY;
        sig[c] = s;
        for (int i = 0; i < d->nrow; i++) L->w[(size_t)i * d->ncol + c] = 1.0 / s;
    }
    return change;
}

const char *lce_fit_status_word(int st)
{
    switch (st) {
    case LCE_FIT_CONVERGED: return "converged";
    case LCE_FIT_DEGENERATE: return "degenerate";
    case LCE_FIT_AT_BOUND: return "at_bound";
    case LCE_FIT_BUDGET: return "budget";
    case LCE_FIT_STALLED: return "stalled";
    }
    return "?";
}

void lce_fit_result_free(lce_fit_result *r)
{
    lce_free(r->model);
    r->model = NULL;
}

static void lm_free(lm *L)
{
    lce_free(L->w); lce_free(L->rows0); lce_free(L->rowsT); lce_free(L->rowsP);
    lce_free(L->dall); lce_free(L->d2); lce_free(L->J); lce_free(L->r); lce_free(L->rT);
}

/* The scene with n_s, n_z and dt as tol chooses them at p, held there (as if set by --set). */
static int freeze(const lce_params *p, lce_params *q, char *err, size_t errlen)
{
    char kv[96], why[448];
    if (lce_split_choose(p, q, NULL, why, sizeof why) != LCE_OK) return LCE_ENOMEM;
    snprintf(kv, sizeof kv, "n_s=%d", q->n_s);
    int rc = lce_params_set(q, kv, err, errlen);
    snprintf(kv, sizeof kv, "n_z=%d", q->n_z);
    if (rc == LCE_OK) rc = lce_params_set(q, kv, err, errlen);
    snprintf(kv, sizeof kv, "dt=%.17g", q->dt);
    if (rc == LCE_OK) rc = lce_params_set(q, kv, err, errlen);
    return rc;
}

static int setup(lm *L, const lce_params *p, const lce_fit_data *d, const int *key, int nkey, const lce_fit_opts *o,
                 lce_fit_result *r, double *x, char *err, size_t errlen)
{
    const int K = L->K = nkey, NH = L->NH = lce_split_history_ncol();
    L->d = d;
    L->N = d->nobs;
    L->jobs = o && o->jobs > 0 ? o->jobs : 1;
    L->budget = o && o->max_runs > 0 ? o->max_runs : LCE_FIT_RUNS_DEFAULT;
    L->eps = p->tol > 0 ? p->tol : p->rtol;
    L->h_fwd = fmin(fmax(sqrt(L->eps), 1e-6), 0.1);
    L->h_cen = fmin(fmax(cbrt(L->eps), 1e-5), 0.2);
    const size_t per = (size_t)d->nrow * NH, nc = (size_t)d->nrow * d->ncol;
    L->w = lce_calloc(nc, sizeof(double));
    L->rows0 = lce_calloc(per, sizeof(double));
    L->rowsT = lce_calloc(per, sizeof(double));
    L->rowsP = lce_calloc(2 * (size_t)K * per, sizeof(double));
    L->dall = lce_calloc(per * K, sizeof(double));
    L->d2 = lce_calloc(per * K, sizeof(double));
    L->J = lce_calloc((size_t)L->N * K, sizeof(double));
    L->r = lce_calloc((size_t)L->N, sizeof(double));
    L->rT = lce_calloc((size_t)L->N, sizeof(double));
    r->model = lce_calloc(nc ? nc : 1, sizeof(double));
    if (!L->w || !L->rows0 || !L->rowsT || !L->rowsP || !L->dall || !L->d2 || !L->J || !L->r || !L->rT || !r->model) {
        lce_errmsg(err, errlen, "no memory for the fit");
        return LCE_ENOMEM;
    }
    int rc = freeze(p, &L->base, err, errlen);
    if (rc != LCE_OK) return rc;
    L->m = (fit_model){&L->base, d, r->key, K, o ? o->stop : NULL};
    for (int k = 0; k < K; k++) {
        lce_key_info in;
        lce_params_key_info(key[k], &in);
        r->key[k] = key[k];
        double v;
        {   /* the start: the scene's value, through the table's formatter and back */
            char buf[64];
            lce_params_format(p, key[k], buf, sizeof buf);
            v = strtod(buf, NULL);
        }
        r->start[k] = v;
        double span = in.hi - in.lo;
        L->vlo[k] = in.lo_open ? in.lo + fmax(1e-300, 1e-15 * fabs(in.lo)) : in.lo;
        L->vhi[k] = in.hi;
        L->logs[k] = r->logs[k] = in.lo >= 0 && v > 0;
        if (L->logs[k]) {
            L->scale[k] = 1.0;
            x[k] = log(v);
            L->lo[k] = L->vlo[k] > 0 ? log(L->vlo[k]) : x[k] - 50.0;
            L->hi[k] = log(in.hi);
        } else {
            L->scale[k] = v != 0 ? fabs(v) : fmax(1e-3 * span, 1e-300);
            x[k] = v / L->scale[k];
            L->lo[k] = L->vlo[k] / L->scale[k];
            L->hi[k] = L->vhi[k] / L->scale[k];
        }
    }
    for (size_t i = 0; i < nc; i++) L->w[i] = d->has_sig[i % d->ncol] ? 1.0 / d->sig[i] : 1.0;
    return LCE_OK;
}

/* The answer's errors, correlations, intervals from the central Jacobian at x. */
static void finish(lm *L, const double *x, double chi2, lce_fit_result *r)
{
    const int K = L->K;
    double A[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY], g[LCE_FIT_MAXKEY], ev[LCE_FIT_MAXKEY];
    int fr[LCE_FIT_MAXKEY];
    double noise[64];
    normal_eq(L, x, A, g, fr);
    fit_eig(K, A, ev, r->vt);
    r->sv_floor = jac_floor(L, noise);
    int rank = 0;
    for (int i = 0; i < K; i++) {
        r->sv[i] = sqrt(fmax(ev[i], 0.0));
        r->undetermined[i] = !(r->sv[i] > r->sv_floor);
        rank += !r->undetermined[i];
    }
    r->chi2 = chi2;
    r->nobs = L->N;
    r->dof = L->N - rank;
    r->tq = lce_fit_t95(r->sigma_estimated ? r->dof : 0);
    /* covariance of x: V diag(1/sv^2) V^T over the determined directions; the noise is
     * in w already (given, or estimated with reduced chi2 = 1) */
    for (int a = 0; a < K; a++)
        for (int b = 0; b < K; b++) {
            double c = 0.0;
            for (int i = 0; i < K; i++)
                if (!r->undetermined[i]) c += r->vt[i * K + a] * r->vt[i * K + b] / (r->sv[i] * r->sv[i]);
            r->cov[a * K + b] = c;
        }
    for (int k = 0; k < K; k++) {
        double v = x_to_v(L, k, x[k]), sx = sqrt(r->cov[k * K + k]);
        r->value[k] = v;
        r->at_bound[k] = x[k] <= L->lo[k] + 1e-9 * fmax(1.0, fabs(x[k])) || x[k] >= L->hi[k] - 1e-9 * fmax(1.0, fabs(x[k]));
        if (L->logs[k]) {   /* delta method for the error; the interval exp(x +- q sx) */
            r->se[k] = v * sx;
            r->lo95[k] = exp(x[k] - r->tq * sx);
            r->hi95[k] = exp(x[k] + r->tq * sx);
        } else {
            r->se[k] = L->scale[k] * sx;
            r->lo95[k] = v - r->tq * r->se[k];
            r->hi95[k] = v + r->tq * r->se[k];
        }
    }
    for (int a = 0; a < K; a++)
        for (int b = 0; b < K; b++)
            r->corr[a * K + b] = r->cov[a * K + b] / sqrt(r->cov[a * K + a] * r->cov[b * K + b]);
    fit_identify(r, L->d, L->dall, noise, L->scale);
    const lce_fit_data *d = L->d;
    for (int i = 0; i < d->nrow; i++)
        for (int c = 0; c < d->ncol; c++)
            r->model[(size_t)i * d->ncol + c] = L->rows0[(size_t)i * L->NH + d->col[c]];
}

int lce_fit_run(const lce_params *p, const lce_fit_data *d, const int *key, int nkey, const lce_fit_opts *o,
                lce_fit_result *r, char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    lce_warn_init(&r->warn);
    r->nkey = nkey;
    if (nkey < 1 || nkey > LCE_FIT_MAXKEY) { lce_errmsg(err, errlen, "--fit: 1 to %d keys", LCE_FIT_MAXKEY); return LCE_EARG; }
    if (d->nobs <= nkey) {
        lce_errmsg(err, errlen, "%s: %d values cannot determine %d keys (need more values than keys)", d->path, d->nobs, nkey);
        return LCE_EPARSE;
    }
    lm L;
    memset(&L, 0, sizeof L);
    double x[LCE_FIT_MAXKEY], chi2 = INFINITY, lambda = 1e-3;
    int rc = setup(&L, p, d, key, nkey, o, r, x, err, errlen);
    if (rc == LCE_OK) {
        rc = eval_at(&L, x, L.rows0, L.r, &chi2);
        if (rc != LCE_OK) lce_errmsg(err, errlen, "the run at the start failed (%s)", lce_strerror(rc));
    }
    for (int c = 0; c < d->ncol; c++) r->sigma_col[c] = NAN;
    int status = LCE_FIT_CONVERGED, estimating = 0;
    for (int c = 0; c < d->ncol; c++) estimating |= !d->has_sig[c];
    r->sigma_estimated = estimating;
    if (rc == LCE_OK && estimating) {   /* start: each column's rms misfit */
        estimate_sigma(&L, r->sigma_col);
        chi2 = resid(&L, L.rows0, L.r);
    }
    for (int disc = 0; rc == LCE_OK && disc < 2; disc++) {
        rc = lm_iterate(&L, x, &chi2, L.h_fwd, 0, &status, &lambda);
        for (int round = 0; rc == LCE_OK && status == LCE_FIT_CONVERGED && round < 6; round++) {
            rc = lm_iterate(&L, x, &chi2, L.h_cen, 1, &status, &lambda);
            if (rc != LCE_OK || !estimating || status != LCE_FIT_CONVERGED) break;
            double ch = estimate_sigma(&L, r->sigma_col);
            chi2 = resid(&L, L.rows0, L.r);
            weigh(&L);
            if (ch < 0.02) break;
        }
        if (rc != LCE_OK || status != LCE_FIT_CONVERGED) break;
        /* the discretization tol chooses at the answer: the one the fit held? */
        lce_params q = *p, f;
        char e2[256];
        double v[LCE_FIT_MAXKEY];
        for (int k = 0; k < nkey; k++) v[k] = x_to_v(&L, k, x[k]);
        if (fit_set(&q, key, nkey, v, e2, sizeof e2) != LCE_OK || freeze(&q, &f, e2, sizeof e2) != LCE_OK) break;
        if (f.n_s == L.base.n_s && f.n_z == L.base.n_z && f.dt == L.base.dt) break;
        lce_warn_add(&r->warn, "tol chooses another discretization at the fitted values (n_s %d, n_z %d, dt %g s; "
                     "held from the start: n_s %d, n_z %d, dt %g s)%s", f.n_s, f.n_z, f.dt, L.base.n_s, L.base.n_z,
                     L.base.dt, disc ? "" : ": fitted again with it");
        if (disc) break;
        L.base = f;
        rc = eval_at(&L, x, L.rows0, L.r, &chi2);
    }
    if (rc == LCE_OK && estimating) {   /* the noise of the answer's own residuals */
        estimate_sigma(&L, r->sigma_col);
        weigh(&L);
    }
    if (rc == LCE_OK && (L.h_J != L.h_cen || status != LCE_FIT_CONVERGED)) {
        /* stopped early: the errors still from a central Jacobian at the last point (2K runs
         * past a spent budget) */
        rc = jacobian(&L, x, L.h_cen, 1);
    }
    if (rc == LCE_OK) {
        chi2 = resid(&L, L.rows0, L.r);
        r->runs = L.runs;
        r->iters = L.iters;
        r->h_iter = L.h_fwd;
        r->h_final = L.h_cen;
        finish(&L, x, chi2, r);
        r->best = L.base;
        double v[LCE_FIT_MAXKEY];
        for (int k = 0; k < nkey; k++) v[k] = r->value[k];
        fit_set(&r->best, key, nkey, v, err, errlen);
        for (int i = 0; i < nkey; i++)
            if (r->undetermined[i] && status == LCE_FIT_CONVERGED) status = LCE_FIT_DEGENERATE;
        for (int k = 0; k < nkey; k++)
            if (r->at_bound[k]) {
                lce_warn_add(&r->warn, "%s = %g is at the end of its range: its error and interval are not meaningful",
                             lce_params_key(key[k]), r->value[k]);
                if (status == LCE_FIT_CONVERGED) status = LCE_FIT_AT_BOUND;
            }
        if (status == LCE_FIT_BUDGET)
            lce_warn_add(&r->warn, "the run budget (%d runs) was spent before the fit converged: the values are the "
                         "last point reached (raise --max-runs)", L.budget);
        if (status == LCE_FIT_STALLED)
            lce_warn_add(&r->warn, "no step lowered chi2 further though the Gauss-Newton step promised more: the "
                         "model's own error (tol) limits the fit; a smaller tol would let it go on");
        if (!estimating && r->dof > 0) {
            double red = chi2 / r->dof, band = 3.0 * sqrt(2.0 / r->dof);
            if (fabs(red - 1.0) > band)
                lce_warn_add(&r->warn, "chi2/dof = %.3g is more than 3 standard deviations (%.2g) from 1: the sigma "
                             "columns %s the scatter, or the model misses the data; the errors assume the sigmas",
                             red, band, red > 1 ? "understate" : "overstate");
        }
        r->status = status;
    }
    if (rc != LCE_OK && err && !err[0]) lce_errmsg(err, errlen, "the fit stopped: %s", lce_strerror(rc));
    lm_free(&L);
    if (rc != LCE_OK) lce_fit_result_free(r);
    return rc;
}
