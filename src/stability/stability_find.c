/* stability_find.c -- the critical value of a key (stability.h lce_stab_find).
 *
 * sigma(key) = the largest real part of the reduced system's eigenvalues, round-off
 * (|re| <= 1e-12 |lambda|, the level of the neutral unresolved modes of an undamped
 * beam) counted as 0.  The grid: every point a full analysis (steady state continued
 * from the previous point, linearization, all eigenvalues by dgeev, the leading one's
 * eigenvector by inverse iteration); a sign change brackets a crossing.  In the bracket
 * Brent's method (inverse quadratic interpolation and bisection, Brent 1973, "zeroin")
 * on the leading eigenvalue, which is tracked: each evaluation does one complex LU about
 * the eigenvalue predicted from the bracket's ends and inverse iteration, no dgeev.  At
 * the root a full dgeev confirms that the tracked eigenvalue is still the leading one;
 * if not, the bracket is refined again with full solves. */
#include "stability_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"
#include "mesh.h"

/* reasons: a point's (evaluate: up to 1023 bytes) with "KEY = value: " before it fits
 * WHY_LEN; a fine solve's with "on N elements: " FINE_WHY; either with "KEY crossing N "
 * LCE_STAB_NOTE (the compiler checks the sums: -Wformat-truncation) */
#define WHY_LEN 1120
#define FINE_WHY 1200

void lce_stab_find_defaults(lce_stab_find_opts *o)
{
    memset(o, 0, sizeof *o);
    o->points = 16;
    o->rtol = 1e-6;
}

typedef struct {
    const lce_params *base;
    const lce_stab_find_opts *o;
    lce_stab_find_result *res;
    lce_params q;             /* the scene at the key value being evaluated */
    double *th;               /* warm start (the last steady state's angles) */
    int n_cs, have_th;
    char why[WHY_LEN];        /* why the last skipped point was skipped */
    char *err;
    size_t errlen;
} finder;

static double sigma_of(const lce_stab_mode *md)
{
    const double mag = sqrt(md->re * md->re + md->im * md->im);
    return fabs(md->re) <= 1e-12 * mag + 1e-300 ? 0.0 : md->re;
}

/* q = base with key = v, validated; LCE_EPARSE (err) when the scene refuses it. */
static int set_key(finder *f, double v)
{
    char kv[128], e[512];
    f->q = *f->base;
    snprintf(kv, sizeof kv, "%s=%.17g", f->o->key, v);
    int rc = lce_params_set(&f->q, kv, e, sizeof e);
    if (rc == LCE_OK) lce_stab_snap_alpha(&f->q);   /* --find alpha=...:1.5708 */
    if (rc == LCE_OK) rc = lce_params_validate(&f->q, e, sizeof e);
    if (rc == LCE_OK) rc = lce_mesh_validate(&f->q, e, sizeof e);
    if (rc == LCE_ENOMEM) return rc;
    if (rc != LCE_OK) {
        snprintf(f->err, f->errlen, "stability --find %s = %.6g: %s", f->o->key, v, e);
        return LCE_EPARSE;
    }
    return LCE_OK;
}

/* One analysis at key = v: full (dgeev) or tracked about (sr, si).  The point goes on
 * the path; *pt gets it.  LCE_OK (pt->ok says whether the analysis applied), or a hard
 * failure (bad value, no memory). */
static int evaluate(finder *f, double v, int track, double sr, double si, lce_stab_point *pt)
{
    lce_stab_find_result *r = f->res;
    memset(pt, 0, sizeof *pt);
    pt->key = v;
    int rc = set_key(f, v);
    if (rc != LCE_OK) return rc;
    char why[1024] = "";
    r->n_eval++;
    if (lce_stab_applies(&f->q, why, sizeof why) != LCE_OK) goto skip;
    lce_stab *st = lce_stab_alloc(&f->q, &rc);
    if (!st) {
        if (rc == LCE_ENOMEM) return rc;
        snprintf(why, sizeof why, "cannot discretize (%s)", lce_strerror(rc));
        goto skip;
    }
    rc = lce_stab_steady(st, f->have_th ? f->th : NULL, why, sizeof why);
    if (rc == LCE_OK) rc = lce_stab_linearize(st, why, sizeof why);
    if (rc == LCE_OK) {
        memcpy(f->th, st->th, (size_t)f->n_cs * sizeof *f->th);
        f->have_th = 1;
        pt->tip_x = st->info.tip_x;
        pt->tip_y = st->info.tip_y;
        pt->steady_method = st->info.steady_method;
        if (pt->steady_method > r->steady_worst) r->steady_worst = pt->steady_method;
        /* a tracked answer counts only if it is the branch predicted: its frequency
         * within 2 % (or 0.5 1/s) of the prediction */
        int tracked = track && lce_stab_track(st, sr, si, &pt->lead) == LCE_OK &&
                      fabs(pt->lead.im - si) <= 0.02 * fabs(si) + 0.5;
        if (!tracked) {
            rc = lce_stab_eigen(st, 0, 1);   /* the leading one polished, described */
            if (rc == LCE_OK) {
                r->n_full_eig++;
                pt->lead = st->modes[0];
            } else {
                snprintf(why, sizeof why, "eigenvalues failed (%s)", lce_strerror(rc));
            }
        } else {
            r->n_tracked++;
        }
        pt->ok = rc == LCE_OK;
    }
    lce_stab_free(st);
    if (pt->ok) goto done;
skip:
    r->n_skipped++;
    snprintf(f->why, sizeof f->why, "%s = %.6g: %s", f->o->key, v, why);
    if (!r->note[0]) snprintf(r->note, sizeof r->note, "%s = %.6g: %s", f->o->key, v, why);
done:
    if (r->n_path < LCE_STAB_MAXPATH) r->path[r->n_path++] = *pt;
    return LCE_OK;
}

/* Brent's zeroin on sigma in [a, b] (sigma of opposite signs at the ends; Numerical
 * Recipes' zbrent), the leading eigenvalue tracked (track = 1) from the one predicted
 * linearly in key between the current point and the other end of the bracket.
 * LCE_ENEWTON when an iterate is not analysable (f->why): root and width are then the
 * bracket reached (its better end, its width). */
static int brent(finder *f, lce_stab_point pa, lce_stab_point pb, int track, lce_stab_point *root,
                 double *width)
{
    double a = pa.key, b = pb.key, fa = sigma_of(&pa.lead), fb = sigma_of(&pb.lead);
    double c = b, fc = fb, d = b - a, e = d;
    lce_stab_point pc = pb, best = fabs(fa) < fabs(fb) ? pa : pb;
    for (int it = 0; it < 100; it++) {
        if ((fb > 0.0) == (fc > 0.0)) {
            c = a; fc = fa; pc = pa;
            d = e = b - a;
        }
        if (fabs(fc) < fabs(fb)) {   /* b the best so far, c the other end */
            a = b; fa = fb; pa = pb;
            b = c; fb = fc; pb = pc;
            c = a; fc = fa; pc = pa;
        }
        const double tol = 0.5 * f->o->rtol * fabs(b) + 1e-300, xm = 0.5 * (c - b);
        if (fabs(xm) <= tol) break;
        if (fb == 0.0) {   /* sigma 0 to round-off at b (sigma_of): the root is b within the
                            * band |sigma| <= 1e-12 |lambda|, by the secant to c that wide */
            const double band = 2e-12 * sqrt(pb.lead.re * pb.lead.re + pb.lead.im * pb.lead.im);
            *root = pb;
            *width = fc != 0.0 ? fmin(fabs(c - b), band * fabs(c - b) / fabs(fc)) : fabs(c - b);
            return LCE_OK;
        }
        if (fabs(e) >= tol && fabs(fa) > fabs(fb)) {
            const double s = fb / fa;
            double P, Q;
            if (a == c) {
                P = 2.0 * xm * s;
                Q = 1.0 - s;
            } else {
                const double qq = fa / fc, rr = fb / fc;
                P = s * (2.0 * xm * qq * (qq - rr) - (b - a) * (rr - 1.0));
                Q = (qq - 1.0) * (rr - 1.0) * (s - 1.0);
            }
            if (P > 0.0) Q = -Q;
            P = fabs(P);
            if (2.0 * P < fmin(3.0 * xm * Q - fabs(tol * Q), fabs(e * Q))) {
                e = d;
                d = P / Q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b; fa = fb; pa = pb;
        b += fabs(d) > tol ? d : (xm > 0.0 ? tol : -tol);
        const double w = (b - pa.key) / (pc.key - pa.key);
        const double sr = pa.lead.re + w * (pc.lead.re - pa.lead.re);
        const double si = pa.lead.im + w * (pc.lead.im - pa.lead.im);
        int rc = evaluate(f, b, track, sr, si, &pb);
        if (rc != LCE_OK) return rc;
        if (!pb.ok) {   /* [pa, pc] still brackets the sign change */
            *root = fabs(sigma_of(&pa.lead)) <= fabs(sigma_of(&pc.lead)) ? pa : pc;
            *width = fabs(pc.key - pa.key);
            return LCE_ENEWTON;
        }
        fb = sigma_of(&pb.lead);
        if (fabs(fb) <= fabs(sigma_of(&best.lead))) best = pb;
    }
    *root = best;
    *width = fabs(c - b);
    return LCE_OK;
}

/* Whether the leading eigenvalues of two points are one branch (the same rod mode, the
 * frequency within 10 %): only then is it tracked between them. */
static int same_branch(const lce_stab_point *a, const lce_stab_point *b)
{
    const double fa = a->lead.im, fb = b->lead.im;
    return a->lead.rod_mode == b->lead.rod_mode && fabs(fa - fb) <= 0.1 * fmax(fabs(fa), fabs(fb)) + 0.5;
}

/* Refine the crossing between grid points ga, gb into the result. */
static int refine(finder *f, const lce_stab_point *ga, const lce_stab_point *gb)
{
    lce_stab_find_result *r = f->res;
    lce_stab_point root;
    double width;
    int rc = same_branch(ga, gb) ? brent(f, *ga, *gb, 1, &root, &width) : LCE_ENEWTON;
    if (rc == LCE_OK) {   /* confirm: the tracked eigenvalue is the leading one there */
        lce_stab_point full;
        const double s = sigma_of(&root.lead);
        rc = evaluate(f, root.key, 0, 0.0, 0.0, &full);
        if (rc != LCE_OK) return rc;
        const double tol = 1e-6 * (1.0 + fabs(root.lead.im));
        if (!full.ok || fabs(sigma_of(&full.lead) - s) > tol) rc = LCE_ENEWTON;
        else root = full;
    }
    if (rc == LCE_ENEWTON) rc = brent(f, *ga, *gb, 0, &root, &width);
    int refined = 1;
    if (rc == LCE_ENEWTON) {   /* not analysable inside: the bracket is the answer */
        refined = 0;
        rc = LCE_OK;
        if (!r->cross_note[0]) snprintf(r->cross_note, sizeof r->cross_note, "%s", f->why);
    }
    if (rc != LCE_OK) return rc;
    if (r->n_cross >= LCE_STAB_MAXCROSS) return LCE_OK;
    r->crit_refined[r->n_cross] = refined;
    r->crit[r->n_cross] = root.key;
    r->crit_freq[r->n_cross] = root.lead.im / (2.0 * 3.14159265358979323846);
    r->crit_width[r->n_cross] = width;
    r->crit_dir[r->n_cross] = sigma_of(&gb->lead) > 0.0 ? 1 : -1;
    r->n_cross++;
    return LCE_OK;
}

static int cmp_point(const void *a, const void *b)
{
    const double x = ((const lce_stab_point *)a)->key, y = ((const lce_stab_point *)b)->key;
    return x < y ? -1 : x > y;
}

int lce_stab_find(const lce_params *p, const lce_stab_find_opts *o, lce_stab_find_result *res,
                  char *err, size_t errlen)
{
    memset(res, 0, sizeof *res);
    lce_key_info ki;
    int k;
    for (k = 0; k < lce_params_nkeys(); k++)
        if (!strcmp(lce_params_key(k), o->key)) break;
    if (k == lce_params_nkeys() || lce_params_key_info(k, &ki) != LCE_OK || ki.kind != LCE_KEY_REAL) {
        snprintf(err, errlen, "stability --find: '%s' is not a real-valued scene key", o->key);
        return LCE_EPARSE;
    }
    if (!(o->lo < o->hi) || !isfinite(o->lo) || !isfinite(o->hi) || o->points < 3 ||
        o->points > LCE_STAB_MAXPATH / 4 || !(o->rtol > 0.0)) {
        snprintf(err, errlen, "stability --find %s=LO:HI: needs LO < HI (finite) and 3..%d points",
                 o->key, LCE_STAB_MAXPATH / 4);
        return LCE_EPARSE;
    }
    finder f = {p, o, res, *p, NULL, 0, 0, "", err, errlen};
    f.n_cs = (p->quad_s == 2 ? 2 : 1) * p->n_s;
    if (!(f.th = lce_calloc((size_t)f.n_cs, sizeof *f.th))) return LCE_ENOMEM;
    const int logx = o->lo > 0.0 && o->hi / o->lo >= 10.0, G = o->points;
    lce_stab_point prev = {0}, cur;
    int rc = LCE_OK, have_prev = 0;
    for (int c = 0; c < LCE_STAB_MAXCROSS; c++) {
        res->crit_err[c] = res->crit_freq_err[c] = NAN;
        res->crit_n_s[c] = p->n_s;
    }
    for (int g = 0; g < G && rc == LCE_OK; g++) {
        const double t = (double)g / (G - 1);
        const double v = g == G - 1 ? o->hi : logx ? o->lo * pow(o->hi / o->lo, t) : o->lo + t * (o->hi - o->lo);
        rc = evaluate(&f, v, 0, 0.0, 0.0, &cur);
        if (rc == LCE_OK) res->n_grid++;
        if (rc == LCE_OK && cur.ok) res->n_grid_ok++;
        if (rc != LCE_OK || !cur.ok) { have_prev = 0; continue; }
        if (have_prev && (sigma_of(&prev.lead) > 0.0) != (sigma_of(&cur.lead) > 0.0)) {
            rc = refine(&f, &prev, &cur);
            if (!o->all && res->n_cross > 0) break;
        }
        prev = cur;
        have_prev = 1;
    }
    lce_free(f.th);
    qsort(res->path, (size_t)res->n_path, sizeof *res->path, cmp_point);
    return rc;
}

void lce_stab_skipped_ranges(const lce_stab_find_result *res, const char *key, char *buf, size_t len)
{
    size_t o = 0;
    if (len) buf[0] = '\0';
    for (int k = 0; k < res->n_path;) {
        if (res->path[k].ok) { k++; continue; }
        int j = k;
        while (j + 1 < res->n_path && !res->path[j + 1].ok) j++;
        char item[160];
        if (j == k) snprintf(item, sizeof item, "%s%s = %.6g", o ? ", " : "", key, res->path[k].key);
        else
            snprintf(item, sizeof item, "%s%s = %.6g .. %.6g (%d points)", o ? ", " : "", key, res->path[k].key,
                     res->path[j].key, j - k + 1);
        const size_t n = strlen(item);
        if (o + n + 4 > len) {   /* no room: say so, never cut silently */
            if (len >= 4) snprintf(buf + (o + 4 <= len ? o : len - 4), 4, "...");
            return;
        }
        memcpy(buf + o, item, n + 1);
        o += n;
        k = j + 1;
    }
}

/* ---- errors: the crossing again on a finer mesh, Richardson (issue 21) ------------- */

#define NS_MAX 128   /* lce_stab_find_err grows n_s at most to this */

/* dsigma/dkey at x from the analysed points of the path nearest on either side (the
 * grid's and Brent's); NAN when there are none. */
static double path_slope(const lce_stab_find_result *r, double x)
{
    const lce_stab_point *lo = NULL, *hi = NULL;
    for (int k = 0; k < r->n_path; k++) {
        const lce_stab_point *q = &r->path[k];
        if (!q->ok) continue;
        if (q->key < x && (!lo || q->key > lo->key)) lo = q;
        if (q->key > x && (!hi || q->key < hi->key)) hi = q;
    }
    if (!lo || !hi) return NAN;
    return (sigma_of(&hi->lead) - sigma_of(&lo->lead)) / (hi->key - lo->key);
}

/* The crossing of direction dir near x0 on pf's mesh: sigma at x0 (the eigenvalue
 * tracked from the coarse crossing's, 0 + i omega0), a step toward the
 * root by the slope (1.5x the secant's, so that one step usually brackets it; doubled
 * while sigma keeps its sign, at most 8 steps, within [lo, hi]), then refine (Brent,
 * tracked, confirmed by a full solve).  LCE_OK with *crit, *freq [Hz]; LCE_ENEWTON when
 * not found (why); LCE_ENOMEM.  The evaluations are counted into main. */
static int fine_cross(const lce_params *pf, const lce_stab_find_opts *o, lce_stab_find_result *main,
                      double x0, double slope, int dir, double omega0, double *crit, double *freq, char *why,
                      size_t wl)
{
    lce_stab_find_result *r = lce_calloc(1, sizeof *r);
    if (!r) return LCE_ENOMEM;
    char e[LCE_STAB_NOTE] = "";
    finder f = {pf, o, r, *pf, NULL, 0, 0, "", e, sizeof e};
    f.n_cs = (pf->quad_s == 2 ? 2 : 1) * pf->n_s;
    if (!(f.th = lce_calloc((size_t)f.n_cs, sizeof *f.th))) {
        lce_free(r);
        return LCE_ENOMEM;
    }
    lce_stab_point pa, pb;
    /* the coarse crossing's branch (sigma 0, omega0), not whatever leads at x0: on a finer
     * mesh an unresolved mode of the coarse one may lead where the branch is just below 0 */
    int found = 0, rc = evaluate(&f, x0, 1, 0.0, omega0, &pa);
    const double scale = fmax(fabs(x0), 1e-3 * (o->hi - o->lo));
    snprintf(why, wl, "on %d elements: no sign change of sigma near %s = %.6g", pf->n_s, o->key, x0);
    if (rc == LCE_OK && pa.ok) {
        double sa = sigma_of(&pa.lead);
        double step = -1.5 * sa / slope;
        if (!isfinite(step) || (step > 0.0) != (sa * dir < 0.0)) step = (sa * dir < 0.0 ? 1.0 : -1.0) * 1e-2 * scale;
        step = copysign(fmin(fmax(fabs(step), 1e-7 * scale), 0.1 * scale), step);
        if (sa == 0.0) {
            found = 1;
            *crit = x0;
            *freq = pa.lead.im / (2.0 * 3.14159265358979323846);
        }
        for (int k = 0; k < 8 && rc == LCE_OK && !found; k++) {
            const double x1 = fmin(fmax(pa.key + step, o->lo), o->hi);
            if (x1 == pa.key) break;   /* at the end of the range */
            rc = evaluate(&f, x1, 1, pa.lead.re + slope * (x1 - pa.key), pa.lead.im, &pb);
            if (rc != LCE_OK) break;
            if (!pb.ok) {
                snprintf(why, wl, "on %d elements: %s", pf->n_s, f.why);
                break;
            }
            const double sb = sigma_of(&pb.lead);
            if (sb == 0.0 || (sb > 0.0) != (sa > 0.0)) {
                found = 2;
                break;
            }
            pa = pb;
            sa = sb;
            step *= 2.0;
        }
        if (found == 2) {
            const lce_stab_point lo = pa.key < pb.key ? pa : pb, hi = pa.key < pb.key ? pb : pa;
            rc = refine(&f, &lo, &hi);
            found = 0;
            if (rc == LCE_OK && r->n_cross == 1 && r->crit_refined[0] && r->crit_dir[0] == dir) {
                found = 1;
                *crit = r->crit[0];
                *freq = r->crit_freq[0];
            } else if (rc == LCE_OK) {
                snprintf(why, wl, "on %d elements: the crossing %s (%s)", pf->n_s,
                         r->n_cross != 1 || r->crit_dir[0] == dir ? "was not refined" : "has the other direction",
                         f.why[0] ? f.why : "tracking lost");
            }
        }
    } else if (rc == LCE_OK) {
        snprintf(why, wl, "on %d elements: %s", pf->n_s, f.why);
    }
    main->n_eval += r->n_eval;
    main->n_full_eig += r->n_full_eig;
    main->n_tracked += r->n_tracked;
    if (r->steady_worst > main->steady_worst) main->steady_worst = r->steady_worst;
    lce_free(f.th);
    lce_free(r);
    if (rc == LCE_EPARSE) rc = LCE_ENEWTON;   /* a value the finer scene refuses: no estimate */
    return rc != LCE_OK ? rc : found ? LCE_OK : LCE_ENEWTON;
}

int lce_stab_find_err(const lce_params *p, const lce_stab_find_opts *o, int grow, double target,
                      lce_stab_find_result *res, char *err, size_t errlen)
{
    const int N = p->n_s, Nc = N / 2;
    if (Nc < 2) {
        int rc = lce_stab_find(p, o, res, err, errlen);
        if (rc == LCE_OK && res->n_cross && !res->cross_note[0])
            snprintf(res->cross_note, sizeof res->cross_note, "n_s = %d: too few elements for a coarser solve, "
                     "no error estimate", N);
        return rc;
    }
    lce_params pc = *p;
    pc.n_s = Nc;
    int rc = lce_stab_find(&pc, o, res, err, errlen);
    if (rc != LCE_OK) return rc;
    for (int c = 0; c < res->n_cross; c++) {
        res->crit_coarse[c] = res->crit_fine[c] = res->crit[c];
        res->freq_coarse[c] = res->freq_fine[c] = res->crit_freq[c];
        res->crit_n_s[c] = res->crit_n_s_coarse[c] = Nc;
        if (!res->crit_refined[c]) continue;   /* a bracket only: no estimate */
        const double slope = path_slope(res, res->crit[c]);
        double xc = res->crit[c], fc = res->crit_freq[c];
        int nc = Nc, n = N;
        for (;;) {
            lce_params pf = *p;
            pf.n_s = n;
            double xf = NAN, ff = NAN;
            char why[FINE_WHY];
            const int vr = lce_mesh_validate(&pf, why, sizeof why);
            if (vr == LCE_ENOMEM) return vr;
            rc = vr == LCE_OK
                     ? fine_cross(&pf, o, res, xc, slope, res->crit_dir[c], 2.0 * 3.14159265358979323846 * fc, &xf,
                                  &ff, why, sizeof why)
                     : LCE_ENEWTON;
            if (rc == LCE_ENEWTON) {
                if (!res->cross_note[0])
                    snprintf(res->cross_note, sizeof res->cross_note, "%s crossing %d %s", o->key, c + 1, why);
                rc = LCE_OK;
                break;
            }
            if (rc != LCE_OK) return rc;
            const double r = (double)n / nc, q = 1.0 / (r * r - 1.0);   /* order 2 */
            res->crit_fine[c] = xf;
            res->freq_fine[c] = ff;
            res->crit_coarse[c] = xc;
            res->freq_coarse[c] = fc;
            res->crit_n_s[c] = n;
            res->crit_n_s_coarse[c] = nc;
            res->crit[c] = xf + q * (xf - xc);
            res->crit_freq[c] = ff + q * (ff - fc);
            res->crit_err[c] = q * fabs(xf - xc);
            res->crit_freq_err[c] = q * fabs(ff - fc);
            const int met = res->crit_err[c] <= target * fabs(res->crit[c]) &&
                            res->crit_freq_err[c] <= target * fabs(res->crit_freq[c]);
            if (!grow || met || 2 * n > NS_MAX) break;
            xc = xf;
            fc = ff;
            nc = n;
            n *= 2;
        }
    }
    return LCE_OK;
}
