/* stability_tol.c -- the analysis' discretization from tol, the light along the beam as
 * rounded, and the leading eigenvalue on the coarser mesh (stability.h; issue 21, 22).
 *
 * A critical value converges at second order in the elements and hardly moves with the
 * layers (docs/stability.md, Discretization: oscill at alpha = 1.2 with relaxation and
 * damping, uniform n_s = 16, 32, 64: differences 2.06, 0.52, ratio 4.0; oscill_sustained
 * 4.67, 1.17; n_z 8 -> 16: 6e-7 relative).  The measured constant of the relative error
 * e = K/n_s^2 on uniform meshes (J_c at 16 elements against the extrapolation): 0.94
 * (oscill, alpha = 1.2), 0.58 (oscill_sustained); K below is the larger, rounded up.
 * The graded mesh the scenes ship (10:1, for the thin unbleached layer of oscill's
 * decay = off run) errs 3.7x more on the same count: the analysis takes a uniform one.
 * The chosen n_s is what the model asks for; the error stated is not the model's but
 * Richardson's from a second solve on n_s/2 (lce_stab_find_err), and n_s is doubled where
 * that exceeds the target. */
#include "stability_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mesh.h"
#include "split.h"

#define K_STAB 1.0
#define NS_MAX 128

int lce_stab_snap_alpha(lce_params *p)
{
    const double half_pi = 1.57079632679489661923, pi = 3.14159265358979323846;
    const double d = remainder(p->alpha - half_pi, pi);   /* alpha - (pi/2 + k pi) */
    if (d == 0.0 || !(fabs(d) <= LCE_STAB_ALPHA_SNAP)) return 0;
    p->alpha -= d;
    return 1;
}

double lce_stab_ns_error(int n_s) { return K_STAB / ((double)n_s * n_s); }

static int set_on_line(const lce_params *p, const char *name)
{
    for (int k = 0; k < lce_params_nkeys(); k++)
        if (!strcmp(lce_params_key(k), name)) return p->line_of[k] < 0;
    return 0;
}

int lce_stab_choose(const lce_params *in, lce_params *out, int *grow, char *buf, size_t len)
{
    *out = *in;
    *grow = 0;
    size_t o = 0;
    if (len) buf[0] = '\0';
    if (lce_stab_snap_alpha(out))
        lce_fmt_put(buf, len, &o, "alpha %.17g -> pi/2 (within %g: the light along the straight beam); ", in->alpha,
                    LCE_STAB_ALPHA_SNAP);
    if (!(in->tol > 0.0)) {
        lce_fmt_put(buf, len, &o, "as set (tol = 0)");
        return o < len ? LCE_OK : LCE_ENOMEM;
    }
    const double target = LCE_STAB_TOL_FACTOR * in->tol;
    /* n_z: the run's choice (the bleaching front's layers, the thermal curvature's) */
    lce_params run;
    char scratch[512];
    int rc = lce_split_choose(in, &run, NULL, scratch, sizeof scratch);
    if (rc != LCE_OK) return rc;
    if (run.n_z != in->n_z) lce_fmt_put(buf, len, &o, "n_z %d -> %d (as a run: h/d = %.3g)", in->n_z, run.n_z, in->h / in->d);
    else lce_fmt_put(buf, len, &o, "n_z %d as set", in->n_z);
    out->n_z = run.n_z;
    /* the grading: uniform, where the threshold errs least */
    if (set_on_line(in, "mesh_grade") || in->mesh_grade == 1.0)
        lce_fmt_put(buf, len, &o, "; mesh_grade %g as set", in->mesh_grade);
    else {
        out->mesh_grade = 1.0;
        lce_fmt_put(buf, len, &o, "; mesh_grade %g -> 1 (uniform: a critical value errs 3.7x less)", in->mesh_grade);
    }
    /* n_s: K/n^2 <= target, even (the coarse solve has n/2) */
    int need = (int)ceil(sqrt(K_STAB / target));
    need = need < 8 ? 8 : need > NS_MAX ? NS_MAX : need + (need & 1);
    if (set_on_line(in, "n_s")) {
        lce_fmt_put(buf, len, &o, "; n_s %d as set (needs %d: critical values ~%.1e relative at %d, "
                    "target %.0e = %g tol)", in->n_s, need, lce_stab_ns_error(in->n_s), in->n_s, target,
                    LCE_STAB_TOL_FACTOR);
    } else {
        int n = in->n_s > need ? in->n_s + (in->n_s & 1) : need;
        if (n > NS_MAX) n = in->n_s;
        out->n_s = n;
        *grow = 1;
        lce_fmt_put(buf, len, &o, "; n_s %d -> %d (critical values ~%.1e relative, target %.0e = %g tol)", in->n_s, n,
                    lce_stab_ns_error(n), target, LCE_STAB_TOL_FACTOR);
    }
    char e[512];
    rc = lce_mesh_validate(out, e, sizeof e);   /* allocates: its failure is not bad input */
    if (rc != LCE_OK) return rc == LCE_ENOMEM ? rc : LCE_EPARSE;
    return o < len ? LCE_OK : LCE_ENOMEM;
}

int lce_stab_mode_coarse(const lce_params *p, const lce_stab_mode *md, double *re, double *im)
{
    if (p->n_s < 4) return LCE_EARG;
    lce_params pc = *p;
    pc.n_s = p->n_s / 2;
    int rc;
    lce_stab *st = lce_stab_alloc(&pc, &rc);
    if (!st) return rc == LCE_ENOMEM ? rc : LCE_ENEWTON;
    char why[LCE_STAB_NOTE];
    lce_stab_mode out;
    rc = lce_stab_steady(st, NULL, why, sizeof why);
    if (rc == LCE_OK) rc = lce_stab_linearize(st, why, sizeof why);
    if (rc == LCE_OK) rc = lce_stab_track(st, md->re, md->im, &out);
    /* md's branch: the frequency within 2 % (or 0.5 1/s), as a tracked point of --find */
    if (rc == LCE_OK && !(fabs(out.im - md->im) <= 0.02 * fabs(md->im) + 0.5)) rc = LCE_ENEWTON;
    lce_stab_free(st);
    if (rc == LCE_OK) {
        *re = out.re;
        *im = out.im;
        return LCE_OK;
    }
    return rc == LCE_ENOMEM ? rc : LCE_ENEWTON;
}
