/* cycle_branch.c -- a branch of cycles in a key (cycle.h): natural-parameter continuation
 * from lo to hi, each point Newton-Krylov from the cycle before it (lce_cycle_start_from),
 * the step halved on failure and grown after an easy point; the multipliers of every
 * point and the events between points located by linear interpolation of their test
 * functions, between points whose multipliers pass their checks only (docs/cycle.md).  Not pseudo-arclength: a fold of cycles ends the branch (it
 * is reported when the amplitude multiplier approaches +1, not passed). */
#include "cycle_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lce_alloc.h"
#include "lce_error.h"

void lce_cycle_branch_defaults(lce_cycle_branch_opts *o)
{
    memset(o, 0, sizeof *o);
    o->max_points = 64;
}

/* p with key = v into q.  LCE_OK or LCE_EPARSE (err). */
static int with_key(const lce_params *p, const char *key, double v, lce_params *q, char *err, size_t errlen)
{
    char kv[128];
    *q = *p;
    snprintf(kv, sizeof kv, "%s=%.17g", key, v);
    int rc = lce_params_set(q, kv, err, errlen);
    if (rc == LCE_OK) rc = lce_params_validate(q, err, errlen);
    return rc == LCE_OK ? LCE_OK : LCE_EPARSE;
}

/* the leading real multiplier but the trivial one and the ringing (the amplitude's), and
 * the modulus of the leading complex pair (0: none) */
static void tests_of(const lce_cycle_result *r, double *mu_real, double *mod_pair)
{
    *mu_real = NAN;
    *mod_pair = 0.0;
    for (int k = 1; k < r->n_mu; k++) {
        const double re = r->mu_re[k], im = r->mu_im[k], m = hypot(re, im);
        if (r->n_ringing && hypot(re + 1.0, im) < 0.2) continue;
        if (im == 0.0 && re > 0.0 && isnan(*mu_real)) *mu_real = re;
        if (im != 0.0 && m > *mod_pair) *mod_pair = m;
    }
}

static void events(lce_cycle_branch *b)
{
    if (b->n < 2) return;
    const lce_cycle_point *a = &b->pt[b->n - 2], *z = &b->pt[b->n - 1];
    if (a->r.stable < 0 || z->r.stable < 0) return;   /* multipliers not trusted at either end */
    double ra, pa, rz, pz;
    tests_of(&a->r, &ra, &pa);
    tests_of(&z->r, &rz, &pz);
    const double fa[2] = {ra - 1.0, pa - 1.0}, fz[2] = {rz - 1.0, pz - 1.0};
    const int kind[2] = {1, 2};
    for (int q = 0; q < 2 && b->n_ev < LCE_CYCLE_MAXEV; q++) {
        if (!(fa[q] * fz[q] < 0.0) || (q == 1 && (pa == 0.0 || pz == 0.0))) continue;
        const double s = fa[q] / (fa[q] - fz[q]);
        lce_cycle_event *e = &b->ev[b->n_ev++];
        e->kind = kind[q];
        e->key = a->key + s * (z->key - a->key);
        e->freq = a->r.freq + s * (z->r.freq - a->r.freq);
        e->after = b->n - 1;
    }
}

int lce_cycle_continue(const lce_params *p, const lce_cycle_opts *o, const lce_cycle_branch_opts *bo,
                       lce_cycle_branch *b, char *err, size_t errlen)
{
    memset(b, 0, sizeof *b);
    b->hopf_key = b->hopf_freq = NAN;
    if (!(bo->lo < bo->hi) || !isfinite(bo->lo) || !isfinite(bo->hi)) {
        lce_errmsg(err, errlen, "cycle --continue: needs LO < HI");
        return LCE_EPARSE;
    }
    /* two parameter sets, the last point's and the one being tried (each solver keeps its
     * own by pointer) */
    lce_params *qs = lce_calloc(2, sizeof *qs);
    if (!qs) return LCE_ENOMEM;
    lce_params *q[2] = {&qs[0], &qs[1]};
    int rc = with_key(p, bo->key, bo->lo, q[0], err, errlen);
    if (rc == LCE_OK) rc = with_key(p, bo->key, bo->hi, q[1], err, errlen);
    if (rc != LCE_OK) {
        lce_free(qs);
        return rc;
    }
    const double ds0 = bo->ds > 0.0 ? bo->ds : (bo->hi - bo->lo) / 16.0;
    const double ds_min = bo->ds_min > 0.0 ? bo->ds_min : ds0 / 64.0, ds_max = bo->ds_max > 0.0 ? bo->ds_max : 4.0 * ds0;
    const int maxp = bo->max_points > 0 && bo->max_points < LCE_CYCLE_MAXPT ? bo->max_points : LCE_CYCLE_MAXPT;
    with_key(p, bo->key, bo->lo, q[0], err, errlen);
    lce_cycle *prev = lce_cycle_alloc(q[0], o, &rc);
    if (!prev) {
        lce_errmsg(err, errlen, "cycle --continue: cannot set up at %s = %g (%s)", bo->key, bo->lo, lce_strerror(rc));
        lce_free(qs);
        return rc;
    }
    rc = lce_cycle_warm(prev, 0.0, err, errlen);
    if (rc == LCE_OK) rc = lce_cycle_solve(prev, err, errlen);
    if (rc == LCE_OK) rc = lce_cycle_floquet(prev, err, errlen);
    if (rc != LCE_OK) {
        lce_cycle_free(prev);
        lce_free(qs);
        return rc;
    }
    b->pt[0].key = bo->lo;
    lce_cycle_get(prev, &b->pt[0].r);
    b->n = 1;
    b->maps = b->pt[0].r.maps;
    double key = bo->lo, ds = ds0;
    int cur = 1;
    while (key < bo->hi * (1.0 - 1e-12) && b->n < maxp) {
        const double next = fmin(key + ds, bo->hi);
        char e2[512];
        if ((rc = with_key(p, bo->key, next, q[cur], e2, sizeof e2)) != LCE_OK) {
            snprintf(b->note, sizeof b->note, "%.200s", e2);
            break;
        }
        lce_cycle *c = lce_cycle_alloc(q[cur], o, &rc);
        if (!c) {
            snprintf(b->note, sizeof b->note, "cannot set up at %s = %g (%s)", bo->key, next, lce_strerror(rc));
            break;
        }
        rc = lce_cycle_start_from(c, prev, e2, sizeof e2);
        if (rc == LCE_OK) rc = lce_cycle_solve(c, e2, sizeof e2);
        if (rc == LCE_OK) rc = lce_cycle_floquet(c, e2, sizeof e2);
        lce_cycle_result r;
        lce_cycle_get(c, &r);
        b->maps += r.maps;
        if (rc != LCE_OK) {
            lce_cycle_free(c);
            ds *= 0.5;
            if (ds < ds_min) {
                snprintf(b->note, sizeof b->note, "stopped at %.32s = %.9g: no cycle within %g of it (%.120s)", bo->key, key,
                         2.0 * ds, e2);
                break;
            }
            continue;
        }
        lce_cycle_free(prev);
        prev = c;
        key = next;
        b->pt[b->n].key = key;
        b->pt[b->n].r = r;
        b->n++;
        events(b);
        cur = 1 - cur;
        if (r.newton_iters < 12) ds = fmin(1.5 * ds, ds_max);
    }
    if (!b->note[0] && key < bo->hi * (1.0 - 1e-12))
        snprintf(b->note, sizeof b->note, "stopped at %s = %.9g: %d points (the most asked)", bo->key, key, b->n);
    lce_cycle_free(prev);
    lce_free(qs);
    return LCE_OK;
}
