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
    }
    return "?";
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

typedef struct {
    int K;                /* full cycles */
    int c0, cK;           /* first/last crossing: index of the sample ending its interval */
    double u0, uK;        /* first/last crossing time */
    double a_last;        /* amplitude of the last full cycle */
    double sx, sy, sxx, sxy; /* least squares of ln a_j on c_j - u0 */
    double pm, pm2;       /* Welford mean and sum of squared deviations of the periods */
    double ecyc;          /* sum over cycles of the largest E_kin */
} scan_t;

/* One pass: crossings of `level` with band `band`, and the per-cycle sums. */
static void scan(const series *s, double level, double band, scan_t *r)
{
    const double *y = s->y;
    *r = (scan_t){0};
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
            r->sx += x; r->sy += ly; r->sxx += x * x; r->sxy += x * ly;
            double per = u - uprev, d = per - r->pm;
            r->pm += d / r->K;
            r->pm2 += d * (per - r->pm);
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

static int inputs_ok(const lce_osc_opts *o, int n, const double *t, const double *y)
{
    if (!o || !t || !y || n < 2) return 0;
    if (!(o->scale > 0) || !(o->static_tol >= 0) || !(o->hysteresis >= 0 && o->hysteresis < 1) ||
        o->min_cycles < 2 || !(o->period_tol >= 0) || !(o->envelope_tol >= 0) || !(o->free_tol >= 0))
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

int lce_osc_analyze_num(const lce_osc_opts *o, int n, const double *t, const double *y,
                        const double *W_light, const double *W_diss, const double *W_num,
                        const double *E_kin, lce_osc *out)
{
    *out = (lce_osc){LCE_OSC_STATIC, 0, NAN, NAN, NAN, NAN, 0.0, 0.0, NAN, NAN, NAN, NAN, NAN,
                     n > 0 && t ? t[0] : NAN, n > 0 && t ? t[n - 1] : NAN};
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
    if (R <= o->static_tol * o->scale) return LCE_OK;   /* static */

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
