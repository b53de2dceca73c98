/* light_shade.c -- self-shadowing (key shadow = on): which share of each cross-section's
 * face receives the light when the beam may stand in its own way (light.h for the
 * contract).  Not in the paper (its eqs. 14-15 light every face point with c != 0).
 *
 * Geometry in the frame of the light: xi = x cos a - y sin a across the ray, eta =
 * x sin a + y cos a along it (toward the source).  A ray from the face point F is the
 * half line xi = xi_F, eta > eta_F; a chord [v_j, v_j+1] crosses it when xi_F lies in
 * the half-open xi-range of the chord and the crossing's eta exceeds eta_F.
 *
 * Why a straight beam is never shaded: along the beam d(xi)/dS = lambda cos(th + a) =
 * lambda c, so xi is strictly monotonic wherever the lit face does not flip; the beam
 * then crosses each line xi = const once, and the face point, h/2 off the centre line on
 * the side the light comes from, lies above the beam on its own line (within the beam's
 * reach, R > h/2): no ray can cross.  The test is skipped then (every fraction is 1.0,
 * so shadow = on reproduces shadow = off bit for bit).  A straight beam lit along its
 * own axis (c ~ 6e-17) is the limit: the ray runs parallel to the centre line h/2 off.
 *
 * Shadow edges move continuously with the shape; the lit share of an interval is found
 * by locating each edge between two samples (the vertices inside the interval and its
 * ends) by bisection, so the staggered iteration sees a continuous map shape -> light
 * (a per-section on/off mask would jump by a whole section and can chatter).
 */
#include "light.h"

#include <math.h>

#include "lce_alloc.h"
#include "lce_assert.h"

struct lce_shade {
    int cap;
    double *xi, *eta;      /* per vertex, light frame [m] */
    signed char *lit;      /* per vertex: its face point is lit */
};

typedef struct {           /* one call's polyline in the light frame */
    int n_v;
    const double *S, *x, *y, *th;
    const double *xi, *eta;
    double ca, sa, h2, alpha;
} geom;

lce_shade *lce_light_shade_alloc(int n_v, int *rc)
{
    if (rc) *rc = LCE_EARG;
    if (n_v < 2) return NULL;
    if (rc) *rc = LCE_ENOMEM;
    lce_shade *w = lce_calloc(1, sizeof *w);
    if (!w) return NULL;
    w->cap = n_v;
    w->xi = lce_calloc((size_t)n_v, sizeof(double));
    w->eta = lce_calloc((size_t)n_v, sizeof(double));
    w->lit = lce_calloc((size_t)n_v, 1);
    if (!w->xi || !w->eta || !w->lit) {
        lce_light_shade_free(w);
        return NULL;
    }
    if (rc) *rc = LCE_OK;
    return w;
}

void lce_light_shade_free(lce_shade *w)
{
    if (!w) return;
    lce_free(w->xi);
    lce_free(w->eta);
    lce_free(w->lit);
    lce_free(w);
}

/* The chord k (0 <= k <= n_v - 2) with S_k <= S <= S_k+1, the first such. */
static int chord_of(const geom *g, double S)
{
    int lo = 0, hi = g->n_v - 2;
    while (lo < hi) {   /* first k with S_{k+1} >= S */
        int mid = (lo + hi) / 2;
        if (g->S[mid + 1] >= S) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

/* Face point at S in the light frame: centre line and angle linear on chord k. */
static void face_point(const geom *g, int k, double S, double *fxi, double *feta)
{
    double x, y, th;
    if (S == g->S[k]) {
        x = g->x[k]; y = g->y[k]; th = g->th[k];
    } else if (S == g->S[k + 1]) {
        x = g->x[k + 1]; y = g->y[k + 1]; th = g->th[k + 1];
    } else {
        double l = (S - g->S[k]) / (g->S[k + 1] - g->S[k]);
        x = g->x[k] + l * (g->x[k + 1] - g->x[k]);
        y = g->y[k] + l * (g->y[k + 1] - g->y[k]);
        th = g->th[k] + l * (g->th[k + 1] - g->th[k]);
    }
    double f = cos(th + g->alpha) >= 0.0 ? g->h2 : -g->h2;   /* lit face, as light.c */
    x -= f * sin(th);
    y += f * cos(th);
    *fxi = x * g->ca - y * g->sa;
    *feta = x * g->sa + y * g->ca;
}

/* Is the face point at S lit?  Chords next to S (the one or two holding it and one more
 * on each side) are its own neighbourhood and are not tested. */
static int lit_at(const geom *g, double S)
{
    int k = chord_of(g, S);
    int klo = k - 1, khi = k + 1;
    if (S == g->S[k + 1] && k + 1 < g->n_v - 1) khi = k + 2;   /* S on vertex k+1 */
    double fxi, feta;
    face_point(g, k, S, &fxi, &feta);
    const double *xi = g->xi, *eta = g->eta;
    for (int j = 0; j < g->n_v - 1; j++) {
        if (j >= klo && j <= khi) continue;
        double d0 = xi[j] - fxi, d1 = xi[j + 1] - fxi;
        if ((d0 <= 0.0) == (d1 <= 0.0)) continue;   /* half-open: a vertex counts once */
        double s = d0 / (d0 - d1);
        if (eta[j] + s * (eta[j + 1] - eta[j]) > feta) return 0;
    }
    return 1;
}

/* The lit length of [lo, hi] whose ends have predicates plo != phi: the edge by bisection. */
static double edge_part(const geom *g, double lo, double hi, int plo, double tol)
{
    double a = lo, b = hi;
    while (b - a > tol) {
        double m = 0.5 * (a + b);
        if (m <= a || m >= b) break;
        if (lit_at(g, m) == plo) a = m;
        else b = m;
    }
    double e = 0.5 * (a + b);
    return plo ? e - lo : hi - e;
}

/* Lit share of [a, b]: samples at a, the vertices inside, b. */
static double interval_frac(const geom *g, const signed char *vlit, double a, double b)
{
    if (!(b > a)) return lit_at(g, a) ? 1.0 : 0.0;
    const double tol = 1e-10 * (b - a);
    int k = chord_of(g, a);
    double s0 = a, lit_len = 0.0;
    int p0 = a == g->S[k] ? vlit[k] : a == g->S[k + 1] ? vlit[k + 1] : lit_at(g, a);
    int any_dark = !p0;
    int j = k + 1;
    while (j < g->n_v && g->S[j] <= a) j++;
    for (;;) {
        double s1;
        int p1;
        if (j < g->n_v && g->S[j] < b) {
            s1 = g->S[j];
            p1 = vlit[j];
            j++;
        } else {
            s1 = b;
            p1 = (j < g->n_v && g->S[j] == b) ? vlit[j] : lit_at(g, b);
        }
        if (!p1) any_dark = 1;
        if (p0 && p1) lit_len += s1 - s0;
        else if (p0 != p1) lit_len += edge_part(g, s0, s1, p0, tol);
        if (s1 >= b) break;
        s0 = s1;
        p0 = p1;
    }
    if (!any_dark) return 1.0;
    double f = lit_len / (b - a);
    return f < 0.0 ? 0.0 : f > 1.0 ? 1.0 : f;
}

int lce_light_shade(lce_shade *w, const lce_params *p, int n_v, const double *S_v,
                    const double *x_v, const double *y_v, const double *th_v, int n,
                    const double *a, const double *b, double *frac)
{
    if (n_v < 2 || n_v > w->cap) return LCE_EARG;
    for (int j = 1; j < n_v; j++) LCE_ASSERT(S_v[j] > S_v[j - 1]);
    geom g = {n_v, S_v, x_v, y_v, th_v, w->xi, w->eta, cos(p->alpha), sin(p->alpha),
              0.5 * p->h, p->alpha};
    int up = 0, down = 0;
    for (int j = 0; j < n_v; j++) {
        w->xi[j] = x_v[j] * g.ca - y_v[j] * g.sa;
        w->eta[j] = x_v[j] * g.sa + y_v[j] * g.ca;
        if (j > 0) {
            up += w->xi[j] > w->xi[j - 1];
            down += w->xi[j] < w->xi[j - 1];
        }
    }
    if (up == n_v - 1 || down == n_v - 1) {   /* xi strictly monotonic: nothing is shaded */
        for (int i = 0; i < n; i++) frac[i] = 1.0;
        return 0;
    }
    for (int j = 0; j < n_v; j++) w->lit[j] = (signed char)lit_at(&g, S_v[j]);
    int shaded = 0;
    for (int i = 0; i < n; i++) {
        double lo = fmax(a[i], S_v[0]), hi = fmin(b[i], S_v[n_v - 1]);
        frac[i] = interval_frac(&g, w->lit, lo, hi < lo ? lo : hi);
        shaded += frac[i] < 1.0;
    }
    return shaded;
}
