/* metrics.c -- oscillation metrics of a sampled tip history (definitions in metrics.h).
 *
 * Two streaming passes over the caller's arrays: upward crossings of a level with
 * hysteresis (a Schmitt trigger), each located on the cubic through the four samples
 * around it; per cycle the refined extremes; least squares of ln(amplitude) against
 * time for the growth rate; Welford's running variance for the period scatter.
 */
#include "metrics.h"

#include <limits.h>
#include <math.h>
#include <stddef.h>

#include "lce_alloc.h"
#include "lce_error.h"

void lce_osc_defaults(lce_osc_opts *o, double scale)
{
    o->scale = scale;
    o->static_tol = 1e-6;
    o->hysteresis = 0.1;
    o->min_cycles = 3;
    o->period_tol = 0.05;
    o->envelope_tol = 1e-3;
    o->free_tol = 1e-3;
    o->dissipative = 0;
    o->settle_tol = 1e-3;
    o->rest_tol = 2e-4;
    o->period_err = 0.0;
    o->amp_err = 0.0;
}

int lce_osc_window_start(int n, const double *t, double frac)
{
    if (n <= 0 || frac >= 1.0) return 0;
    double t0 = t[n - 1] - frac * (t[n - 1] - t[0]);
    int i = 0;
    while (i < n - 1 && t[i] < t0) i++;
    return i;
}

const char *lce_osc_state_name(lce_osc_state s)
{
    switch (s) {
    case LCE_OSC_STATIC: return "static";
    case LCE_OSC_TOO_FEW_CYCLES: return "too_few_cycles";
    case LCE_OSC_APERIODIC: return "aperiodic";
    case LCE_OSC_GROWING: return "growing";
    case LCE_OSC_DECAYING: return "decaying";
    case LCE_OSC_FREE_VIBRATION: return "free_vibration";
    case LCE_OSC_LIMIT_CYCLE: return "limit_cycle";
    case LCE_OSC_APPROACHING_CYCLE: return "approaching_cycle";
    case LCE_OSC_SHRINKING: return "shrinking";
    }
    return "?";
}

int lce_osc_settled(lce_osc_state s)
{
    return s == LCE_OSC_STATIC || s == LCE_OSC_FREE_VIBRATION || s == LCE_OSC_LIMIT_CYCLE;
}

typedef struct {
    int n;
    const double *t, *y, *wl, *wd, *wn, *ek;
} series;

/* y[k] or, at an interior discrete extremum, the vertex of the parabola through
 * k-1, k, k+1: q(s) = y_k + b s + a s^2, s = t - t_k. */
static double refine(const series *s, int k)
{
    if (k <= 0 || k >= s->n - 1) return s->y[k];
    const double *t = s->t, *y = s->y;
    double h1 = t[k] - t[k - 1], h2 = t[k + 1] - t[k];
    double d1 = (y[k] - y[k - 1]) / h1, d2 = (y[k + 1] - y[k]) / h2;
    double a = (d2 - d1) / (h1 + h2), b = d2 - a * h2;
    if (a == 0.0) return y[k];
    double sv = -b / (2.0 * a);
    if (!(sv >= -h1 && sv <= h2)) return y[k];
    return y[k] - b * b / (4.0 * a);
}

/* Refined max and min of y over samples [i0, i1]. */
static void extremes(const series *s, int i0, int i1, double *mx, double *mn)
{
    int kmax = i0, kmin = i0;
    for (int k = i0 + 1; k <= i1; k++) {
        if (s->y[k] > s->y[kmax]) kmax = k;
        if (s->y[k] < s->y[kmin]) kmin = k;
    }
    *mx = fmax(s->y[kmax], refine(s, kmax));
    *mn = fmin(s->y[kmin], refine(s, kmin));
}

/* Root of p(t) = level in [t[i-1], t[i]] with p the interpolant through samples
 * max(0, i-2) .. min(n-1, i+1) (Newton form); y[i-1] < level <= y[i]. */
static double crossing_time(const series *s, int i, double level)
{
    const double *t = s->t, *y = s->y;
    int lo = i - 2 < 0 ? 0 : i - 2, hi = i + 1 > s->n - 1 ? s->n - 1 : i + 1;
    int np = hi - lo + 1;
    double c[4], x[4];
    for (int k = 0; k < np; k++) { x[k] = t[lo + k]; c[k] = y[lo + k]; }
    for (int j = 1; j < np; j++)
        for (int k = np - 1; k >= j; k--) c[k] = (c[k] - c[k - 1]) / (x[k] - x[k - j]);
    double a = t[i - 1], b = t[i];
    if (y[i] == level) return b;
    double u = a + (b - a) * (level - y[i - 1]) / (y[i] - y[i - 1]); /* the chord's root */
    for (int it = 0; it < 60; it++) {
        double p = c[np - 1], dp = 0.0;
        for (int k = np - 2; k >= 0; k--) {
            dp = dp * (u - x[k]) + p;
            p = p * (u - x[k]) + c[k];
        }
        double f = p - level;
        if (f < 0) a = u;
        else b = u;
        double un = dp != 0.0 ? u - f / dp : 0.5 * (a + b);
        if (!(un > a && un < b)) un = 0.5 * (a + b);
        double step = fabs(un - u);
        u = un;
        if (step <= 1e-15 * (t[i] - t[i - 1]) || b - a <= 1e-15 * (t[i] - t[i - 1])) break;
    }
    return u;
}

/* Linear interpolation of v over interval [i-1, i] at time u. */
static double lin_at(const series *s, const double *v, int i, double u)
{
    double w = (u - s->t[i - 1]) / (s->t[i] - s->t[i - 1]);
    return v[i - 1] + w * (v[i] - v[i - 1]);
}

/* Per-cycle data (centre c_j, amplitude a_j, period P_j) in at most NSLOT slots: past
 * NSLOT cycles the slots are merged in pairs (each then holds 2, 4, ... cycles), so the
 * envelope fit and the scatter see every cycle (one a slot up to NSLOT cycles) in a
 * fixed amount of stack, whatever the window holds. */
#define NSLOT 512
typedef struct {
    int n, w;             /* slots used, cycles a full slot holds */
    double cnt[NSLOT], st[NSLOT], sa[NSLOT], saa[NSLOT], sp[NSLOT], spp[NSLOT];
} slots_t;

static void slot_add(slots_t *z, double c, double a, double per)
{
    if (z->w < 1) z->w = 1;
    if (z->n == 0 || z->cnt[z->n - 1] >= z->w) {
        if (z->n == NSLOT) { /* merge pairs */
            for (int i = 0; i < NSLOT / 2; i++) {
                z->cnt[i] = z->cnt[2 * i] + z->cnt[2 * i + 1];
                z->st[i] = z->st[2 * i] + z->st[2 * i + 1];
                z->sa[i] = z->sa[2 * i] + z->sa[2 * i + 1];
                z->saa[i] = z->saa[2 * i] + z->saa[2 * i + 1];
                z->sp[i] = z->sp[2 * i] + z->sp[2 * i + 1];
                z->spp[i] = z->spp[2 * i] + z->spp[2 * i + 1];
            }
            z->n = NSLOT / 2;
            z->w *= 2;
        }
        int k = z->n++;
        z->cnt[k] = z->st[k] = z->sa[k] = z->saa[k] = z->sp[k] = z->spp[k] = 0.0;
    }
    int k = z->n - 1;
    z->cnt[k] += 1.0;
    z->st[k] += c;
    z->sa[k] += a;
    z->saa[k] += a * a;
    z->sp[k] += per;
    z->spp[k] += per * per;
}

typedef struct {
    int K;                /* full cycles */
    int c0, cK;           /* first/last crossing: index of the sample ending its interval */
    double u0, uK;        /* first/last crossing time */
    double a_last;        /* amplitude of the last full cycle */
    double c_last;        /* its centre */
    double sx, sy, sxx, sxy; /* least squares of ln a_j on c_j - u0 */
    double pm, pm2;       /* Welford mean and sum of squared deviations of the periods */
    double ecyc;          /* sum over cycles of the largest E_kin */
    slots_t z;            /* the cycles, for the envelope fit and the scatter */
} scan_t;

/* One pass: crossings of `level` with band `band`, and the per-cycle sums. */
static void scan(const series *s, double level, double band, scan_t *r)
{
    const double *y = s->y;
    r->K = r->c0 = r->cK = 0;
    r->u0 = r->uK = r->a_last = r->c_last = r->sx = r->sy = r->sxx = r->sxy = r->pm = r->pm2 = r->ecyc = 0.0;
    r->z.n = 0;
    r->z.w = 1;
    r->c0 = -1;
    int armed = 0, cand = -1, prev = -1;
    double uprev = 0.0;
    for (int i = 1; i < s->n; i++) {
        if (y[i - 1] < level && y[i] >= level && armed) cand = i;
        if (y[i] < level - band) { armed = 1; cand = -1; }
        if (!(armed && cand > 0 && y[i] > level + band)) continue;
        double u = crossing_time(s, cand, level);
        armed = 0;
        if (prev < 0) {
            r->c0 = cand;
            r->u0 = u;
        } else { /* cycle [uprev, u]: samples prev .. cand-1 lie inside */
            double mx, mn;
            extremes(s, prev, cand - 1, &mx, &mn);
            double a = 0.5 * (mx - mn), x = 0.5 * (uprev + u) - r->u0, ly = log(a);
            r->K++;
            r->a_last = a;
            r->c_last = 0.5 * (uprev + u);
            r->sx += x; r->sy += ly; r->sxx += x * x; r->sxy += x * ly;
            double per = u - uprev, d = per - r->pm;
            r->pm += d / r->K;
            r->pm2 += d * (per - r->pm);
            slot_add(&r->z, r->c_last, a, per);
            if (s->ek) {
                double e = s->ek[prev];
                for (int k = prev; k < cand; k++) e = fmax(e, s->ek[k]);
                r->ecyc += e;
            }
        }
        r->cK = cand;
        r->uK = u;
        prev = cand;
        uprev = u;
        cand = -1;
    }
}

/* Trapezoidal mean of y over [u0, uK] (crossings in the intervals ending at c0, cK). */
static double cycle_mean(const series *s, const scan_t *r)
{
    const double *t = s->t, *y = s->y;
    double y0 = lin_at(s, y, r->c0, r->u0), yK = lin_at(s, y, r->cK, r->uK);
    double sum = 0.5 * (y0 + y[r->c0]) * (t[r->c0] - r->u0);
    for (int k = r->c0 + 1; k <= r->cK - 1; k++) sum += 0.5 * (y[k - 1] + y[k]) * (t[k] - t[k - 1]);
    sum += 0.5 * (y[r->cK - 1] + yK) * (r->uK - t[r->cK - 1]);
    return sum / (r->uK - r->u0);
}

/* ---- the envelope and the scatter ------------------------------------------------------ */

/* Determinant of the symmetric 3x3 matrix m and, into inv (may be NULL), its inverse. */
static double inv3(const double m[3][3], double inv[3][3])
{
    double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1], c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2],
           c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    if (!inv || det == 0.0) return det;
    inv[0][0] = c00 / det; inv[1][0] = c01 / det; inv[2][0] = c02 / det;
    inv[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
    inv[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
    inv[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
    inv[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
    inv[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
    inv[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
    return det;
}

/* Weighted least squares (weight: cycles a slot holds) of the slots' mean amplitude (per
 * = 0) or mean period (per = 1) on the basis 1, x(t): x = e^{-lam (t - tr)}, or t - tr
 * for lam = 0.  Fills *A, *c (value = A + c x) and returns the residual sum of squares
 * over the cycles (a merged slot: its cycles' own scatter about their mean plus the
 * mean's residual); INFINITY when the basis is degenerate. */
static double fit2(const slots_t *z, int i0, int per, double tr, double lam, double *A, double *c)
{
    double sw = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
    for (int i = i0; i < z->n; i++) {
        double w = z->cnt[i], s = z->st[i] / w - tr, x = lam != 0.0 ? exp(-lam * s) : s;
        double v = (per ? z->sp[i] : z->sa[i]) / w;
        sw += w; sx += w * x; sxx += w * x * x; sy += w * v; sxy += w * x * v;
    }
    double den = sw * sxx - sx * sx;
    if (!(den > 1e-14 * sw * sxx)) return INFINITY;
    *c = (sw * sxy - sx * sy) / den;
    *A = (sy - *c * sx) / sw;
    double S = 0.0;
    for (int i = i0; i < z->n; i++) {
        double w = z->cnt[i], s = z->st[i] / w - tr, x = lam != 0.0 ? exp(-lam * s) : s;
        double sum = per ? z->sp[i] : z->sa[i], sq = per ? z->spp[i] : z->saa[i], mean = sum / w;
        double d = mean - (*A + *c * x);
        S += w * d * d + (w > 1.0 ? fmax(0.0, sq - sum * mean) : 0.0);
    }
    return S;
}

/* The envelope a(t) = A + c e^{-lam (t - tr)} fitted to the cycles' amplitudes by variable
 * projection: for each lam the linear fit (fit2), lam over a grid of lam T in +-[0.05, 40]
 * (T the span of the cycle centres), then golden section about the best; the
 * standard errors of A and c from the Jacobian (1, x, -c (t - tr) x) and the residual
 * variance S / (K - 3). */
typedef struct {
    int ok;
    double A, c, lam, sA, sc, S;
} efit_t;

#define NGRID 48
static efit_t env_fit(const slots_t *z, int i0, double tr)
{
    efit_t f = {0, NAN, NAN, NAN, NAN, NAN, NAN};
    double K = 0.0;
    for (int i = i0; i < z->n; i++) K += z->cnt[i];
    if (K < 6 || z->n - i0 < 6) return f;
    double T = (z->st[z->n - 1] / z->cnt[z->n - 1] - z->st[i0] / z->cnt[i0]);
    if (!(T > 0.0)) return f;
    double best = INFINITY, mu_b = 0.0, g[2 * NGRID];
    for (int k = 0; k < 2 * NGRID; k++) { /* -40 .. -0.05, 0.05 .. 40, geometric */
        int j = k < NGRID ? NGRID - 1 - k : k - NGRID;
        double mu = 0.05 * pow(800.0, (double)j / (NGRID - 1));
        g[k] = k < NGRID ? -mu : mu;
    }
    int kb = -1;
    for (int k = 0; k < 2 * NGRID; k++) {
        double A, c, S = fit2(z, i0, 0, tr, g[k] / T, &A, &c);
        if (S < best) { best = S; kb = k; }
    }
    if (kb < 0) return f;
    double lo = g[kb > 0 ? kb - 1 : kb], hi = g[kb < 2 * NGRID - 1 ? kb + 1 : kb];
    if (lo < 0.0 && hi > 0.0) { /* the grid's gap about 0: stay on the best's side */
        if (g[kb] > 0.0) lo = 0.5 * g[kb];
        else hi = 0.5 * g[kb];
    }
    const double gr = 0.6180339887498949;
    double a = lo, b = hi, x1 = b - gr * (b - a), x2 = a + gr * (b - a), A, c;
    double f1 = fit2(z, i0, 0, tr, x1 / T, &A, &c), f2 = fit2(z, i0, 0, tr, x2 / T, &A, &c);
    for (int it = 0; it < 80 && b - a > 1e-9 * fabs(b); it++) {
        if (f1 <= f2) { b = x2; x2 = x1; f2 = f1; x1 = b - gr * (b - a); f1 = fit2(z, i0, 0, tr, x1 / T, &A, &c); }
        else { a = x1; x1 = x2; f1 = f2; x2 = a + gr * (b - a); f2 = fit2(z, i0, 0, tr, x2 / T, &A, &c); }
    }
    mu_b = f1 <= f2 ? x1 : x2;
    if (fmin(f1, f2) > best) mu_b = g[kb];
    f.lam = mu_b / T;
    f.S = fit2(z, i0, 0, tr, f.lam, &f.A, &f.c);
    if (!isfinite(f.S)) return f;
    double N[3][3] = {{0}}, Ni[3][3];
    for (int i = i0; i < z->n; i++) {
        double w = z->cnt[i], s = z->st[i] / w - tr, x = exp(-f.lam * s);
        double J[3] = {1.0, x, -f.c * s * x};
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++) N[p][q] += w * J[p] * J[q];
    }
    if (inv3(N, Ni) == 0.0) return f;
    double s2 = f.S / (K - 3);
    f.sA = sqrt(fmax(0.0, s2 * Ni[0][0]));
    f.sc = sqrt(fmax(0.0, s2 * Ni[1][1]));
    f.ok = isfinite(f.A) && isfinite(f.c) && isfinite(f.sA) && isfinite(f.sc);
    return f;
}

/* Half range of y about its least-squares quadratic in t over the window. */
static double swing(const series *s)
{
    const double *t = s->t, *y = s->y;
    int n = s->n;
    double tc = 0.5 * (t[0] + t[n - 1]), h = 0.5 * (t[n - 1] - t[0]);
    double M[3][3] = {{0}}, Mi[3][3], b[3] = {0};
    for (int i = 0; i < n; i++) {
        double x = (t[i] - tc) / h, v[3] = {1.0, x, x * x};
        for (int p = 0; p < 3; p++) {
            b[p] += v[p] * y[i];
            for (int q = 0; q < 3; q++) M[p][q] += v[p] * v[q];
        }
    }
    double q[3] = {y[0], 0.0, 0.0};
    if (n >= 3 && inv3(M, Mi) != 0.0)
        for (int p = 0; p < 3; p++) q[p] = Mi[p][0] * b[0] + Mi[p][1] * b[1] + Mi[p][2] * b[2];
    double mx = -INFINITY, mn = INFINITY;
    for (int i = 0; i < n; i++) {
        double x = (t[i] - tc) / h, d = y[i] - (q[0] + x * (q[1] + x * q[2]));
        mx = fmax(mx, d);
        mn = fmin(mn, d);
    }
    return 0.5 * (mx - mn);
}

static int inputs_ok(const lce_osc_opts *o, int n, const double *t, const double *y)
{
    if (!o || !t || !y || n < 2) return 0;
    if (!(o->scale > 0) || !(o->static_tol >= 0) || !(o->hysteresis >= 0 && o->hysteresis < 1) ||
        o->min_cycles < 2 || !(o->period_tol >= 0) || !(o->envelope_tol >= 0) || !(o->free_tol >= 0) ||
        !(o->settle_tol > 0) || !(o->rest_tol >= 0) || !(o->period_err >= 0) || !(o->amp_err >= 0))
        return 0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(t[i]) || !isfinite(y[i])) return 0;
        if (i > 0 && !(t[i] > t[i - 1])) return 0;
    }
    return 1;
}

static lce_osc_state classify(const lce_osc_opts *o, const lce_osc *m, int ledger)
{
    if (m->cycles < o->min_cycles) return LCE_OSC_TOO_FEW_CYCLES;
    if (m->period_cv > o->period_tol) return LCE_OSC_APERIODIC;
    if (m->growth_per_cycle > o->envelope_tol) return LCE_OSC_GROWING;
    if (m->growth_per_cycle < -o->envelope_tol) return LCE_OSC_DECAYING;
    if (!ledger) return o->dissipative ? LCE_OSC_LIMIT_CYCLE : LCE_OSC_FREE_VIBRATION;
    double wl = m->W_light_cycle, sink = (isnan(m->W_diss_cycle) ? 0.0 : m->W_diss_cycle) +
                                         (isnan(m->W_num_cycle) ? 0.0 : m->W_num_cycle);
    if (fabs(wl) <= o->free_tol * m->E_cycle) return LCE_OSC_FREE_VIBRATION;
    if (wl < 0) return LCE_OSC_DECAYING;
    return sink >= 0.5 * wl ? LCE_OSC_LIMIT_CYCLE : LCE_OSC_GROWING;
}

int lce_osc_analyze(const lce_osc_opts *o, int n, const double *t, const double *y,
                    const double *W_light, const double *W_diss, const double *E_kin,
                    lce_osc *out)
{
    return lce_osc_analyze_num(o, n, t, y, W_light, W_diss, NULL, E_kin, out);
}

/* Does the decay slow down?  ln a = p + q (t - tr) + r (t - tr)^2 over the slots (their
 * mean amplitude, weighted by their cycles): r > 0 by more than two standard errors and
 * the rate q + 2 r s changing by more than a tenth of |q| over the window W. */
static int decay_slows(const slots_t *z, int K, double tr, double W)
{
    if (K < 6 || z->n < 6) return 0;
    double N[3][3] = {{0}}, Ni[3][3], b[3] = {0};
    for (int i = 0; i < z->n; i++) {
        double w = z->cnt[i], s = z->st[i] / w - tr, v[3] = {1.0, s, s * s}, ly = log(z->sa[i] / w);
        for (int p = 0; p < 3; p++) {
            b[p] += w * v[p] * ly;
            for (int q = 0; q < 3; q++) N[p][q] += w * v[p] * v[q];
        }
    }
    if (inv3(N, Ni) == 0.0) return 0;
    double c[3];
    for (int p = 0; p < 3; p++) c[p] = Ni[p][0] * b[0] + Ni[p][1] * b[1] + Ni[p][2] * b[2];
    double S = 0.0;
    for (int i = 0; i < z->n; i++) {
        double w = z->cnt[i], s = z->st[i] / w - tr, d = log(z->sa[i] / w) - (c[0] + s * (c[1] + s * c[2]));
        S += w * d * d;
    }
    double sr = sqrt(fmax(0.0, S / (K - 3) * Ni[2][2]));
    return c[2] > 2.0 * sr && 2.0 * c[2] * W > 0.1 * fabs(c[1]);
}

/* Where the envelope is heading: the fit over the window's cycles (F) and over those of
 * its later half (H).  The approach need not be one exponential (a nonlinear one speeds
 * up or slows down as it closes in), so a fit's limit has a bias that grows with how far
 * back the fit reaches: extrapolated in that reach (Richardson, reach 1 and 1/2 -> 0),
 * A = 2 A_H - A_F, with the correction |A_H - A_F| (plus two standard errors of A_H) as
 * its error; the rate likewise, 2 lam_H - lam_F (lam_H if that is not above 0); the
 * distance left D = (A_H + c_H) - A at the window's end.  Only where the window holds
 * enough of the approach's curvature, lam W >= 1/2 (W the window): a fit that sees
 * less of it extrapolates over more than two windows, and on oscill_sustained that gave
 * limits off by twice the error the split of the window claims (docs/sweep.md). */
typedef struct {
    int ok;
    double A, err, D, lam;
} heading_t;

#define CURVE_MIN 0.5
static heading_t combine(const efit_t *F, const efit_t *H, double W)
{
    heading_t e = {0, NAN, NAN, NAN, NAN};
    if (!(F->ok && H->ok && F->lam > 0.0 && H->lam > 0.0 && (F->c > 0.0) == (H->c > 0.0))) return e;
    if (!(F->lam * W >= CURVE_MIN)) return e;
    e.A = 2.0 * H->A - F->A;
    e.err = fabs(H->A - F->A) + 2.0 * H->sA;
    e.D = H->A + H->c - e.A;
    e.lam = 2.0 * H->lam - F->lam > 0.0 ? 2.0 * H->lam - F->lam : H->lam;
    e.ok = isfinite(e.A) && isfinite(e.err) && isfinite(e.D);
    return e;
}

/* The errors of freq and amp (metrics.h), from the cycles in r. */
static void errors(const lce_osc_opts *o, const series *s, const scan_t *r, const efit_t *f, lce_osc *m)
{
    const int K = r->K;
    if (K < 3) return;
    const double P = (r->uK - r->u0) / K, reach = m->t_last - 0.5 * (r->u0 + r->uK);
    double A, b, Sp = fit2(&r->z, 0, 1, r->uK, 0.0, &A, &b);   /* P_j = A + b (c_j - u_K) */
    if (!isfinite(Sp)) { Sp = r->pm2; b = 0.0; }
    double sP = sqrt(Sp / (K - 2));
    /* scatter (two standard errors of K periods), the drift from the crossings' middle
     * (where the mean is) to the window's end, the model's */
    m->freq_err_Hz = m->freq_Hz * (2.0 * sP / (P * sqrt((double)K)) + fabs(b) * reach / P + o->period_err);
    double Sa;
    if (f->ok) Sa = f->S / (K - 3 > 0 ? K - 3 : 1);
    else {
        double c;
        Sa = fit2(&r->z, 0, 0, r->uK, 0.0, &A, &c) / (K - 2);
    }
    double hmax = 0.0;
    for (int i = 1; i < s->n; i++) hmax = fmax(hmax, s->t[i] - s->t[i - 1]);
    double wh = 6.283185307179586 * m->freq_Hz * hmax;
    double drift = isfinite(m->growth_per_s) ? fabs(m->growth_per_s) * m->amp_m * (m->t_last - r->c_last) : 0.0;
    /* scatter (two standard deviations of a cycle about the envelope), the envelope's
     * change from the last cycle to the window's end, the parabola's miss of a sampled
     * sine's peak (at most A (w h)^4 / 16, test_metrics), the model's */
    m->amp_err_m = 2.0 * sqrt(fmax(0.0, isfinite(Sa) ? Sa : 0.0)) + drift + m->amp_m * wh * wh * wh * wh / 16.0 + o->amp_err;
}

#define NEAR 0.25
static void heading(const lce_osc_opts *o, const heading_t *e, int slows, lce_osc *m)
{
    const double thr = o->static_tol * o->scale;
    /* an approach to a limit known better than the distance left to it, and near it */
    const int seen = e->ok && e->err < fabs(e->D) && e->A > thr && fabs(e->D) <= NEAR * fabs(e->A);
    const double left = fabs(e->D);
    m->env_rate_per_s = e->ok ? e->lam : NAN;
    switch (m->state) {
    case LCE_OSC_STATIC:
        m->amp_limit_m = 0.0;
        m->amp_limit_err_m = 0.0;
        return;
    case LCE_OSC_TOO_FEW_CYCLES:
    case LCE_OSC_APERIODIC:
        return;
    case LCE_OSC_LIMIT_CYCLE:
    case LCE_OSC_FREE_VIBRATION:
        if (!(seen && left > o->settle_tol * e->A)) { /* settled: the cycle is this one, */
            m->amp_limit_m = m->amp_m;
            /* give or take what is left of the approach (the fit's limit and its error), or
             * without a fit, one more window of the envelope's measured growth */
            m->amp_limit_err_m = m->amp_err_m + (e->ok ? fabs(m->amp_m - e->A) + e->err
                                                       : fabs(m->growth_per_s) * m->amp_m * (m->t_last - m->t_first));
            return;
        }
        m->state = e->D > 0.0 ? LCE_OSC_APPROACHING_CYCLE : LCE_OSC_GROWING;
        break;
    case LCE_OSC_GROWING:
        if (!(seen && e->D < 0.0)) return;   /* no saturation in sight */
        break;
    case LCE_OSC_DECAYING:
        /* to a cycle only if it is one: above rest_tol L by more than its error (a limit
         * of 10 nm +- 5 nm from a 1-um decay, J = 1e4 at alpha = 1.2, is rest) */
        if (!(seen && e->D > 0.0 && e->A - e->err > o->rest_tol * o->scale)) {
            if (slows) { /* toward a cycle or a slower decay: not known yet */
                m->state = LCE_OSC_SHRINKING;
                return;
            }
            /* to rest */
            m->amp_limit_m = 0.0;
            m->amp_limit_err_m = 0.0;
            if (m->growth_per_s < 0.0 && m->amp_m > thr) m->settle_s = m->t_last + log(m->amp_m / thr) / -m->growth_per_s;
            return;
        }
        m->state = LCE_OSC_APPROACHING_CYCLE;
        break;
    case LCE_OSC_APPROACHING_CYCLE:
    case LCE_OSC_SHRINKING:
        break;
    }
    m->amp_limit_m = e->A;
    m->amp_limit_err_m = e->err;
    m->settle_s = m->t_last + fmax(0.0, log(left / (o->settle_tol * e->A))) / e->lam;
}

int lce_osc_analyze_num(const lce_osc_opts *o, int n, const double *t, const double *y,
                        const double *W_light, const double *W_diss, const double *W_num,
                        const double *E_kin, lce_osc *out)
{
    *out = (lce_osc){LCE_OSC_STATIC, 0, NAN, NAN, NAN, NAN, 0.0, 0.0, NAN, NAN, NAN, NAN, NAN,
                     n > 0 && t ? t[0] : NAN, n > 0 && t ? t[n - 1] : NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    if (!inputs_ok(o, n, t, y)) return LCE_EARG;
    series s = {n, t, y, W_light, W_diss, W_num, E_kin};
    double mx, mn, wmean = 0.0;
    extremes(&s, 0, n - 1, &mx, &mn);
    for (int i = 1; i < n; i++) wmean += 0.5 * (y[i - 1] + y[i]) * (t[i] - t[i - 1]);
    wmean /= t[n - 1] - t[0];
    double R = 0.5 * (mx - mn);
    out->half_range_m = R;
    out->mean_m = wmean;
    out->amp_m = R;
    out->swing_m = swing(&s);
    if (R <= o->static_tol * o->scale) { /* static */
        out->amp_limit_m = out->amp_limit_err_m = 0.0;
        return LCE_OK;
    }

    scan_t r;
    double band = o->hysteresis * R;
    scan(&s, wmean, band, &r);
    if (r.K >= 1) scan(&s, cycle_mean(&s, &r), band, &r);   /* pass 2: whole-cycle level */
    out->cycles = r.K;
    out->growth_per_s = out->growth_per_cycle = NAN;
    if (r.K >= 1) {
        out->freq_Hz = r.K / (r.uK - r.u0);
        out->mean_m = cycle_mean(&s, &r);
        out->amp_m = r.a_last;
        if (W_light) out->W_light_cycle = (lin_at(&s, W_light, r.cK, r.uK) - lin_at(&s, W_light, r.c0, r.u0)) / r.K;
        if (W_diss) out->W_diss_cycle = (lin_at(&s, W_diss, r.cK, r.uK) - lin_at(&s, W_diss, r.c0, r.u0)) / r.K;
        if (W_num) out->W_num_cycle = (lin_at(&s, W_num, r.cK, r.uK) - lin_at(&s, W_num, r.c0, r.u0)) / r.K;
        if (E_kin) out->E_cycle = r.ecyc / r.K;
    }
    if (r.K >= 2) {
        double den = r.K * r.sxx - r.sx * r.sx;
        out->growth_per_s = den > 0 ? (r.K * r.sxy - r.sx * r.sy) / den : 0.0;
        out->growth_per_cycle = out->growth_per_s / out->freq_Hz;
        out->period_cv = sqrt(r.pm2 / r.K) / r.pm;
    }
    out->state = classify(o, out, W_light && E_kin && r.K >= 1);
    /* too few cycles, and what moves is the trend (a creeping mean), not a swing about it */
    if (out->state == LCE_OSC_TOO_FEW_CYCLES && out->swing_m <= o->rest_tol * o->scale) out->state = LCE_OSC_STATIC;
    efit_t f = env_fit(&r.z, 0, out->t_last), h = f;
    if (f.ok) { /* the later half's slots */
        const slots_t *z = &r.z;
        double mid = 0.5 * (z->st[0] / z->cnt[0] + z->st[z->n - 1] / z->cnt[z->n - 1]);
        int ih = 0;
        while (ih < z->n && z->st[ih] / z->cnt[ih] < mid) ih++;
        h = env_fit(z, ih, out->t_last);
    }
    heading_t e = combine(&f, &h, out->t_last - out->t_first);
    errors(o, &s, &r, &f, out);
    heading(o, &e, out->state == LCE_OSC_DECAYING && decay_slows(&r.z, r.K, out->t_last, out->t_last - out->t_first), out);
    return LCE_OK;
}

/* ---- the recorder ------------------------------------------------------------------ */

void lce_osc_rec_free(lce_osc_rec *r)
{
    if (!r) return;
    lce_free(r->t); lce_free(r->y); lce_free(r->ek); lce_free(r->wl); lce_free(r->wd); lce_free(r->wn);
    lce_free(r);
}

lce_osc_rec *lce_osc_rec_alloc(long cap, double t_from, int ledger, int *rc)
{
    *rc = LCE_EARG;
    if (cap < 1 || cap > INT_MAX) return NULL;
    *rc = LCE_ENOMEM;
    lce_osc_rec *r = lce_calloc(1, sizeof *r);
    if (!r) return NULL;
    r->cap = cap;
    r->t_from = t_from;
    r->ledger = ledger != 0;
    size_t n = (size_t)cap;
    int ok = (r->t = lce_calloc(n, sizeof(double))) != NULL;
    ok &= (r->y = lce_calloc(n, sizeof(double))) != NULL;
    ok &= (r->ek = lce_calloc(n, sizeof(double))) != NULL;
    if (r->ledger) {
        ok &= (r->wl = lce_calloc(n, sizeof(double))) != NULL;
        ok &= (r->wd = lce_calloc(n, sizeof(double))) != NULL;
        ok &= (r->wn = lce_calloc(n, sizeof(double))) != NULL;
    }
    if (!ok) { lce_osc_rec_free(r); return NULL; }
    *rc = LCE_OK;
    return r;
}

void lce_osc_rec_push(lce_osc_rec *r, double t, double y, double ek, double wl, double wd, double wn)
{
    if (!(t >= r->t_from)) return;
    if (r->n > 0) {
        long last = r->n < r->cap ? r->n - 1 : (r->head + r->cap - 1) % r->cap;
        if (!(t > r->t[last])) return;
    }
    long k;
    if (r->n < r->cap) k = r->n++;
    else { k = r->head; r->head = (r->head + 1) % r->cap; r->dropped++; }
    r->t[k] = t;
    r->y[k] = y;
    r->ek[k] = ek;
    if (r->ledger) { r->wl[k] = wl; r->wd[k] = wd; r->wn[k] = wn; }
}

static void reverse(double *a, long i, long j)
{
    for (j--; i < j; i++, j--) { double x = a[i]; a[i] = a[j]; a[j] = x; }
}

/* a[0..n) rotated left by k in place (three reversals). */
static void rotate(double *a, long n, long k)
{
    if (!a || k == 0) return;
    reverse(a, 0, k);
    reverse(a, k, n);
    reverse(a, 0, n);
}

int lce_osc_rec_analyze(lce_osc_rec *r, const lce_osc_opts *o, lce_osc *out)
{
    if (r->head) { /* the ring in time order, once */
        double *cols[] = {r->t, r->y, r->ek, r->wl, r->wd, r->wn};
        for (int c = 0; c < 6; c++) rotate(cols[c], r->n, r->head);
        r->head = 0;
    }
    int n = (int)r->n; /* cap <= INT_MAX */
    int rc = lce_osc_analyze_num(o, n, r->t, r->y, r->ledger ? r->wl : NULL, r->ledger ? r->wd : NULL,
                                 r->ledger ? r->wn : NULL, r->ek, out);
    if (n < 2) out->state = LCE_OSC_TOO_FEW_CYCLES;
    return rc;
}
