/* split_shade.c -- the split's part of self-shadowing (shadow = on).  A stage never calls
 * another stage, so the split carries the shape from the rod to the light's shading
 * function (light.h): the beam as a polyline through the nodes, the cross-sections and
 * the element midpoints (the rod's own interpolation, lce_rod_shape_at), and for every
 * cross-section the lit part of its share of S.  The light then receives lit * frac in
 * place of lit (frac = the unshaded share), so with no shadow anywhere (frac = 1.0) the
 * step is bit-identical to shadow = off.
 *
 * Start of step: the accepted shape (computed once at accept, reused by retried steps).
 * End of step: in the first split iteration the shape extrapolated from the last two
 * accepted shapes (as the angle is, split.c), then the rod's iterate: the lit share is
 * continuous in the shape, so the staggered iteration converges as without shading.
 * All memory is taken at alloc.
 */
#include <math.h>
#include <string.h>

#include "lce_alloc.h"
#include "lce_assert.h"
#include "light.h"
#include "split_impl.h"

struct split_shade {
    lce_shade *w;
    int n_v;
    int *ve;                    /* vertex j: element and local coordinate */
    double *vxi, *S_v;
    double *x0, *y0, *th0;      /* accepted shape (start of the step) */
    double *xp, *yp, *thp;      /* the one before (for the first guess) */
    double *x1, *y1, *th1;      /* end of the step: guess, then the rod's iterate */
    double *a, *b;              /* lit part of each cross-section's share [n_all] */
    double *frac;               /* scratch [n_all] */
    double *lit0, *lit1;        /* lit * frac at the start / end of the step [n_all] */
    double lit_len;             /* total lit length of the rod's sections [m] */
    int have_prev;
};

void lce_split_shade_free(lce_split *s)
{
    split_shade *d = s->shd;
    if (!d) return;
    lce_light_shade_free(d->w);
    lce_free(d->ve); lce_free(d->vxi); lce_free(d->S_v);
    lce_free(d->x0); lce_free(d->y0); lce_free(d->th0);
    lce_free(d->xp); lce_free(d->yp); lce_free(d->thp);
    lce_free(d->x1); lce_free(d->y1); lce_free(d->th1);
    lce_free(d->a); lce_free(d->b); lce_free(d->frac); lce_free(d->lit0); lce_free(d->lit1);
    lce_free(d);
    s->shd = NULL;
}

/* The rod's current shape at the vertices. */
static void rod_polyline(const lce_split *s, double *x, double *y, double *th)
{
    const split_shade *d = s->shd;
    for (int j = 0; j < d->n_v; j++) lce_rod_shape_at(s->rod, d->ve[j], d->vxi[j], &x[j], &y[j], &th[j]);
}

/* lit * frac for the shape (x, y, th) into out; the shaded share of the lit length. */
static double shade_into(lce_split *s, const double *x, const double *y, const double *th,
                         double *out)
{
    split_shade *d = s->shd;
    const int na = s->n_all;
    int ns = lce_light_shade(d->w, s->p, d->n_v, d->S_v, x, y, th, na, d->a, d->b, d->frac);
    LCE_ASSERT(ns >= 0);   /* the workspace was made for n_v vertices */
    if (ns <= 0) {   /* no shadow: the paper's light */
        memcpy(out, s->lit, (size_t)na * sizeof *out);
        return 0.0;
    }
    double dark = 0.0;
    for (int i = 0; i < na; i++) {
        out[i] = s->lit[i] * d->frac[i];
        if (i < s->n_cs) dark += (1.0 - d->frac[i]) * (d->b[i] - d->a[i]);
    }
    return d->lit_len > 0.0 ? dark / d->lit_len : 0.0;
}

/* Vertices of element e: xi = 0, its midpoint and its cross-sections, increasing. */
static int element_vertices(const lce_split *s, double *xi)
{
    int m = 0;
    xi[m++] = 0.0;
    double c[3] = {0.5, s->rod->xi[0], s->nq > 1 ? s->rod->xi[1] : 0.5};
    for (int k = 0; k < 3; k++) {   /* insert, keeping order and dropping repeats */
        int i = m;
        while (i > 0 && xi[i - 1] > c[k]) i--;
        if (i > 0 && xi[i - 1] == c[k]) continue;
        for (int t = m; t > i; t--) xi[t] = xi[t - 1];
        xi[i] = c[k];
        m++;
    }
    return m;
}

int lce_split_shade_alloc(lce_split *s)
{
    const lce_params *p = s->p;
    split_shade *d = s->shd = lce_calloc(1, sizeof *d);
    if (!d) return LCE_ENOMEM;
    double exi[4];
    const int per = element_vertices(s, exi), n = s->n_s, na = s->n_all;
    const int nv = d->n_v = per * n + 1;
    size_t V = (size_t)nv, A = (size_t)na;
    d->ve = lce_calloc(V, sizeof(int));
    double **arr[] = {&d->vxi, &d->S_v, &d->x0, &d->y0, &d->th0, &d->xp, &d->yp, &d->thp,
                      &d->x1, &d->y1, &d->th1};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) *arr[k] = lce_calloc(V, sizeof(double));
    double **arr2[] = {&d->a, &d->b, &d->frac, &d->lit0, &d->lit1};
    for (size_t k = 0; k < sizeof arr2 / sizeof arr2[0]; k++) *arr2[k] = lce_calloc(A, sizeof(double));
    int rc;
    d->w = lce_light_shade_alloc(nv, &rc);
    if (!d->w) return rc;
    if (!d->ve) return LCE_ENOMEM;
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        if (!*arr[k]) return LCE_ENOMEM;
    for (size_t k = 0; k < sizeof arr2 / sizeof arr2[0]; k++)
        if (!*arr2[k]) return LCE_ENOMEM;
    for (int e = 0; e < n; e++)
        for (int k = 0; k < per; k++) {
            int j = per * e + k;
            d->ve[j] = e;
            d->vxi[j] = exi[k];
            d->S_v[j] = s->S[e] + exi[k] * (s->S[e + 1] - s->S[e]);   /* as split.c's S_cs */
        }
    d->ve[nv - 1] = n - 1;
    d->vxi[nv - 1] = 1.0;
    d->S_v[nv - 1] = s->S[n];
    /* lit part of each share (as split.c's lit fractions), the probe a point */
    const double tol = 1e-12 * p->L, s_from = p->lit_from * p->L - tol, s_to = p->lit_to * p->L + tol;
    d->lit_len = 0.0;
    for (int e = 0; e < n; e++)
        for (int q = 0; q < s->nq; q++) {
            int i = s->nq * e + q;
            double h = s->S[e + 1] - s->S[e];
            double lo = fmax(s->S[e] + h * q / s->nq, s_from);
            double hi = fmin(s->S[e] + h * (q + 1) / s->nq, s_to);
            d->a[i] = lo;
            d->b[i] = hi > lo ? hi : lo;
            d->lit_len += d->b[i] - d->a[i];
        }
    d->a[s->n_cs] = d->b[s->n_cs] = s->S_cs[s->n_cs];
    rod_polyline(s, d->x0, d->y0, d->th0);
    s->st.shaded_max = shade_into(s, d->x0, d->y0, d->th0, d->lit0);
    return LCE_OK;
}

const double *lce_split_shade_start(const lce_split *s) { return s->shd->lit0; }

const double *lce_split_shade_end(lce_split *s, int first, double dt, int restart)
{
    split_shade *d = s->shd;
    if (first) {
        memcpy(d->x1, d->x0, (size_t)d->n_v * sizeof(double));
        memcpy(d->y1, d->y0, (size_t)d->n_v * sizeof(double));
        memcpy(d->th1, d->th0, (size_t)d->n_v * sizeof(double));
        if (!restart && d->have_prev && s->dt_prev > 0.0) {
            double r = dt / s->dt_prev;
            for (int j = 0; j < d->n_v; j++) {
                d->x1[j] += (d->x0[j] - d->xp[j]) * r;
                d->y1[j] += (d->y0[j] - d->yp[j]) * r;
                d->th1[j] += (d->th0[j] - d->thp[j]) * r;
            }
        }
    } else {
        rod_polyline(s, d->x1, d->y1, d->th1);
    }
    shade_into(s, d->x1, d->y1, d->th1, d->lit1);
    return d->lit1;
}

void lce_split_shade_accept(lce_split *s)
{
    split_shade *d = s->shd;
    double *t;
    t = d->xp; d->xp = d->x0; d->x0 = t;
    t = d->yp; d->yp = d->y0; d->y0 = t;
    t = d->thp; d->thp = d->th0; d->th0 = t;
    d->have_prev = 1;
    rod_polyline(s, d->x0, d->y0, d->th0);
    double f = shade_into(s, d->x0, d->y0, d->th0, d->lit0);
    if (f > 0.0) s->st.shaded_steps++;
    if (f > s->st.shaded_max) s->st.shaded_max = f;
}

void lce_split_shade_state(lce_split *s, lce_state *st)
{
    split_shade *d = s->shd;
    const size_t V = (size_t)d->n_v, A = (size_t)s->n_all;
    LCE_STATE_D(st, "shade.x0", d->x0, V);
    LCE_STATE_D(st, "shade.y0", d->y0, V);
    LCE_STATE_D(st, "shade.th0", d->th0, V);
    LCE_STATE_D(st, "shade.xp", d->xp, V);
    LCE_STATE_D(st, "shade.yp", d->yp, V);
    LCE_STATE_D(st, "shade.thp", d->thp, V);
    LCE_STATE_D(st, "shade.x1", d->x1, V);
    LCE_STATE_D(st, "shade.y1", d->y1, V);
    LCE_STATE_D(st, "shade.th1", d->th1, V);
    LCE_STATE_D(st, "shade.lit0", d->lit0, A);
    LCE_STATE_D(st, "shade.lit1", d->lit1, A);
    LCE_STATE_I(st, "shade.have_prev", &d->have_prev, 1);
}
