/* test_hard.c -- the hard cases of issue 7, each with a physical assertion: intensity
 * 1e6 W/m^2 (bleaching against the exact solution, T against the energy balance), a
 * 200 um beam (thermal bending from the through-thickness gradient), n_z = 1 and n_s = 2
 * (uniform strain, saturation stress), dt = 10 s on 0.2 s pulses (every switch landed),
 * C_ch = 3e-2 (the beam curls past pi/2 and the lit face flips), alpha = pi/2 on a
 * nearly straight beam (the lit face flips every half period), tip_angle0 = 1.5 in the
 * dark (energy conserved, motion bounded).  Coarse meshes and short runs: the whole
 * suite takes a few seconds.  Measured numbers are printed on stderr. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "light.h"
#include "mesh.h"
#include "split.h"
#include "util_check.h"
#include "util_scene.h"

#define LCE_PI 3.14159265358979323846

static void setf(lce_params *p, const char *key, double v)
{
    char kv[96];
    snprintf(kv, sizeof kv, "%s=%.17g", key, v);
    set(p, kv);
}

static int all_finite(const double *a, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(a[i])) return 0;
    return 1;
}

/* Every rod node, n_c and T value finite. */
static int state_finite(const lce_split *s)
{
    const lce_rod *r = s->rod;
    int nn = s->n_s + 1, nc = s->n_all * s->n_z;
    if (!all_finite(r->x, nn) || !all_finite(r->y, nn) || !all_finite(r->theta, nn)) return 0;
    if (!all_finite(s->ph->nc0, nc)) return 0;
    if (s->ht && !all_finite(s->ht->T_n, nc)) return 0;
    return isfinite(r->E_kin) && isfinite(r->E_el) && isfinite(r->E_grav);
}

/* Largest distance of a node from the clamp relative to its arc length S_i (an
 * inextensible rod has <= 1; the strains here are < 1e-2). */
static double max_reach(const lce_split *s)
{
    double m = 0.0;
    for (int i = 1; i <= s->n_s; i++) {
        double q = hypot(s->rod->x[i], s->rod->y[i]) / s->S[i];
        if (q > m) m = q;
    }
    return m;
}

/* Mean over the depth of 1 - n_c after the fluence s = Gamma*J*t at normal incidence,
 * from the exact photobleaching solution 1 - n_c = e^x/(e^s + e^x - 1), x = depth/d:
 * (1/X) ln((e^s + e^X - 1)/e^s), X = h/d, written without overflow. */
static double unbleached_exact(double s, double X)
{
    return log1p(expm1(X) * exp(-s)) / X;
}

/* ---- A1: J = 1e6 W/m^2 ------------------------------------------------------------- */

typedef struct {
    const lce_params *p;
    double cmin;         /* smallest cos(theta + alpha) seen at any cross-section */
    double *cmin_i;      /* the same per cross-section */
    double worst_lo;     /* most negative (u - u_exact(normal)) : must be >= 0 */
    double worst_hi;     /* most positive (u - u_exact(cmin)) : must be <= 0 */
    double Tmax;         /* hottest layer over the run [K] */
    double *loss;        /* accumulated face loss per cross-section [J/m^2] */
    double worst_energy; /* largest relative error of the energy balance */
    int finite;
} j6_ctx;

static void j6_probe(const lce_split *s, void *vctx)
{
    j6_ctx *c = vctx;
    const lce_params *p = c->p;
    const int nz = s->n_z;
    for (int i = 0; i < s->n_all; i++) {
        double cs = cos(s->theta0[i] + p->alpha);
        if (cs < c->cmin_i[i]) c->cmin_i[i] = cs;
        if (cs < c->cmin) c->cmin = cs;
    }
    double X = p->h / p->d, sn = p->Gamma * p->J * s->t;
    double u_fast = unbleached_exact(sn, X);
    double C = p->rho * p->c_s * p->h;       /* heat capacity per face area [J/(m^2 K)] */
    for (int i = 0; i < s->n_all; i++) {
        double nbar = 0.0, Tbar = 0.0;
        for (int j = 0; j < nz; j++) {
            nbar += s->ph->nc0[i * nz + j];
            Tbar += s->ht->T_n[i * nz + j];
            if (s->ht->T_n[i * nz + j] > c->Tmax) c->Tmax = s->ht->T_n[i * nz + j];
        }
        nbar /= nz;
        Tbar /= nz;
        double u = 1.0 - nbar, u_slow = unbleached_exact(sn * c->cmin_i[i], X);
        if (u - u_fast < c->worst_lo) c->worst_lo = u - u_fast;
        if (u - u_slow > c->worst_hi) c->worst_hi = u - u_slow;
        /* absorbed energy (zeta/Gamma) h nbar = stored C (Tbar - T_0) + lost through the faces */
        c->loss[i] += s->ht->loss[i];
        double absorbed = p->zeta / p->Gamma * p->h * nbar;
        double rel = fabs(C * (Tbar - p->T_0) + c->loss[i] - absorbed) / absorbed;
        if (rel > c->worst_energy) c->worst_energy = rel;
    }
    if (!state_finite(s)) c->finite = 0;
}

START_TEST(intensity_1e6_saturates_as_exact_bleaching_and_T_is_bounded)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "decay=off");   /* the exact bleaching bounds have no relaxation */
    set(&p, "J=1e6");
    set(&p, "n_s=8");
    set(&p, "n_z=16");
    set(&p, "adapt=off");
    set(&p, "dt=2e-4");      /* Gamma J = 1000 /s: the bleaching time is ~1 ms */
    set(&p, "dt_shape=0");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    double loss[64] = {0}, cmin_i[64];
    ck_assert_int_le(s->n_all, 64);
    for (int i = 0; i < 64; i++) cmin_i[i] = 1.0;
    j6_ctx c = {&p, 1.0, cmin_i, 0.0, 0.0, p.T_0, loss, 0.0, 1};
    const double t_end = 0.03;
    ck_assert_int_eq(run_to(s, t_end, j6_probe, &c), LCE_OK);
    double X = p.h / p.d;
    double u_end = 0.0, u_pred = 0.0;   /* worst section, and the exact bound for it */
    for (int i = 0; i < s->n_all; i++) {
        double nbar = 0.0;
        for (int j = 0; j < s->n_z; j++) nbar += s->ph->nc0[i * s->n_z + j];
        u_end = fmax(u_end, 1.0 - nbar / s->n_z);
        u_pred = fmax(u_pred, unbleached_exact(p.Gamma * p.J * t_end * cmin_i[i], X));
    }
    /* adiabatic bound: each layer can absorb at most (zeta/Gamma)*1 per volume */
    double dT_adiabatic = p.zeta / (p.Gamma * p.rho * p.c_s);
    double dT_steady = p.zeta * p.d * p.J / (2.0 * p.h_c); /* absorbed <= zeta d J, loss 2 h_c dT */
    fprintf(stderr,
            "J=1e6: cos_min %.4f, u - u_exact(normal) >= %.2e, u - u_exact(cos_min_i) <= %.2e, "
            "max mean(1-n_c) at %.3g s = %.2e (exact bound %.2e), T_max %.3f K (adiabatic bound %.3f, steady %.1f), "
            "energy balance %.2e\n",
            c.cmin, c.worst_lo, c.worst_hi, t_end, u_end, u_pred,
            c.Tmax, p.T_env + dT_adiabatic, p.T_env + dT_steady, c.worst_energy);
    ck_assert(c.finite);
    /* the beam bends fast (tip ~1.2 rad) but the light never grazes: cos > 0 everywhere */
    ck_assert_double_gt(c.cmin, 0.1);
    /* the fluence of section i lies between J cos_min_i t and J t, so 1 - n_c lies
     * between the exact solutions for those two fluences */
    ck_assert_double_ge(c.worst_lo, -1e-9);
    ck_assert_double_le(c.worst_hi, 1e-9);
    /* saturated within the time the exact solution predicts: at t_end every section's
     * 1 - n_c is under its bound (and that bound is small: s = Gamma J t cos_min_i >= 11) */
    ck_assert_double_le(u_end, u_pred + 1e-12);
    ck_assert_double_lt(u_pred, 5e-4);
    /* T finite and bounded: below the adiabatic rise (and far below the steady value) */
    ck_assert_double_le(c.Tmax, p.T_env + dT_adiabatic * (1.0 + 1e-9));
    ck_assert_double_le(c.Tmax, p.T_env + dT_steady);
    /* most of the absorbed heat is still in the beam after 30 ms (cooling time 2 s) */
    ck_assert_double_gt(c.Tmax, p.T_env + 0.95 * dT_adiabatic);
    ck_assert_double_lt(c.worst_energy, 1e-9);
    lce_split_free(s);
}
END_TEST

/* ---- A2: h = 200e-6 m: thermal bending ----------------------------------------------- */

typedef struct {
    double max_th, min_th;  /* tip rotation extremes */
    double ratio_lo, ratio_hi; /* tip rotation / (L C_th dT/dz) once the gradient is set up */
    double t_from;
} thick_ctx;

static void thick_probe(const lce_split *s, void *vctx)
{
    thick_ctx *c = vctx;
    const lce_params *p = s->p;
    double th = s->rod->theta[s->n_s];
    if (th > c->max_th) c->max_th = th;
    if (th < c->min_th) c->min_th = th;
    if (s->t < c->t_from) return;
    /* temperature gradient at the probe from the outer layer centres */
    const int nz = s->n_z;
    const double *T = s->ht->T_n + (size_t)s->n_s * nz;
    double dz = p->h / nz, g = (T[nz - 1] - T[0]) / (p->h - dz);
    /* uniform light along the whole beam: kappa_s uniform = C_th g for a linear profile,
     * and the free beam takes its spontaneous curvature: tip rotation = L C_th g */
    double r = th / (p->L * p->C_th * g);
    if (r < c->ratio_lo) c->ratio_lo = r;
    if (r > c->ratio_hi) c->ratio_hi = r;
}

static thick_ctx run_thick(double h, const char *effects)
{
    lce_params p;
    load(&p, "bend");
    setf(&p, "h", h);
    char kv[64];
    snprintf(kv, sizeof kv, "effects=%s", effects);
    set(&p, kv);
    set(&p, "heat_model=cn");
    set(&p, "n_s=8");
    set(&p, "n_z=32");
    set(&p, "adapt=off");
    set(&p, "dt=0.05");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    thick_ctx c = {-INFINITY, INFINITY, INFINITY, -INFINITY, 0.5};
    ck_assert_int_eq(run_to(s, 3.0, !strcmp(effects, "thermal") ? thick_probe : NULL, &c), LCE_OK);
    if (strcmp(effects, "thermal")) c.max_th = s->rod->theta[s->n_s]; /* unused */
    ck_assert(state_finite(s));
    lce_split_free(s);
    return c;
}

typedef struct { double max_abs; } maxrot_ctx;
static void maxrot_probe(const lce_split *s, void *vctx)
{
    maxrot_ctx *c = vctx;
    double a = fabs(s->rod->theta[s->n_s]);
    if (a > c->max_abs) c->max_abs = a;
}

START_TEST(thick_beam_bends_thermally_toward_the_light)
{
    thick_ctx thick = run_thick(200e-6, "thermal");
    thick_ctx thin = run_thick(10e-6, "thermal");
    /* the chemical rotation of the thin beam, for the "< 1%" reference */
    lce_params p;
    load(&p, "bend");
    set(&p, "effects=chemical");
    set(&p, "n_s=8");
    set(&p, "n_z=32");
    set(&p, "adapt=off");
    set(&p, "dt=0.05");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    maxrot_ctx mc = {0.0};
    ck_assert_int_eq(run_to(s, 3.0, maxrot_probe, &mc), LCE_OK);
    lce_split_free(s);
    double thin_abs = fmax(thin.max_th, -thin.min_th);
    fprintf(stderr,
            "thick thermal: tip rotation max %.4e rad (min %.3e), thin thermal %.4e, thin chemical %.4e; "
            "thick rotation / (L C_th dT/dz) in [%.4f, %.4f]\n",
            thick.max_th, thick.min_th, thin_abs, mc.max_abs, thick.ratio_lo, thick.ratio_hi);
    /* thin: T uniform through the thickness, thermal bending < 1% of chemical */
    ck_assert_double_lt(thin_abs, 0.01 * mc.max_abs);
    /* thick: the gradient (light absorbed in the top d = 8 um of 200 um, conducted down)
     * bends it, hotter top -> more contraction on top -> toward the light (+theta, up),
     * never away */
    ck_assert_double_gt(thick.max_th, 5.0 * thin_abs);
    ck_assert_double_ge(thick.min_th, 0.0);
    /* and by the amount the gradient predicts, kappa_s = C_th dT/dz (linear profile
     * below the absorbing layer; the top 4% is curved, the tip lags the probe a little) */
    ck_assert_double_gt(thick.ratio_lo, 0.85);
    ck_assert_double_lt(thick.ratio_hi, 1.15);
}
END_TEST

/* ---- A3: n_z = 1, n_s = 2 ---------------------------------------------------------- */

typedef struct { double max_kap, max_y, max_th; double min_contraction; int finite; } one_ctx;

static void one_probe(const lce_split *s, void *vctx)
{
    one_ctx *c = vctx;
    for (int i = 0; i < s->n_all; i++) c->max_kap = fmax(c->max_kap, fabs(s->kap_cs[i]));
    for (int i = 0; i <= s->n_s; i++) {
        c->max_y = fmax(c->max_y, fabs(s->rod->y[i]));
        c->max_th = fmax(c->max_th, fabs(s->rod->theta[i]));
    }
    /* free beam, no load: every element takes its spontaneous extension exactly */
    double x = 0.0;
    for (int e = 0; e < s->n_s; e++) x += (s->S[e + 1] - s->S[e]) * (1.0 + s->eps_cs[e]);
    double err = fabs(s->rod->x[s->n_s] - x) / s->p->L;
    if (err > c->min_contraction) c->min_contraction = err;
    if (!state_finite(s)) c->finite = 0;
}

START_TEST(one_layer_two_elements_bend_stays_straight)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "n_s=2");
    set(&p, "n_z=1");
    set(&p, "adapt=off");
    set(&p, "dt=0.1");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    one_ctx c = {0, 0, 0, 0, 1};
    ck_assert_int_eq(run_to(s, 10.0, one_probe, &c), LCE_OK);
    double shrink = 1.0 - s->rod->x[2] / p.L;
    fprintf(stderr, "n_z=1 n_s=2 bend: max|kappa_s| %.3e, max|y| %.3e, max|theta| %.3e, "
            "tip_x vs sum dS(1+eps) %.2e, contraction at 10 s %.4e (C_ch n_c %.4e)\n",
            c.max_kap, c.max_y, c.max_th, c.min_contraction, shrink, p.C_ch * s->ph->nc0[0]);
    ck_assert(c.finite);
    /* one layer: no gradient, no spontaneous curvature, the beam stays straight */
    ck_assert_double_eq(c.max_kap, 0.0);
    ck_assert_double_le(c.max_y, 1e-12 * p.L);
    ck_assert_double_le(c.max_th, 1e-12);
    /* but it contracts, by exactly its spontaneous extension */
    ck_assert_double_lt(c.min_contraction, 1e-12);
    ck_assert_double_gt(shrink, 0.5 * p.C_ch);
    lce_split_free(s);
}
END_TEST

START_TEST(one_layer_two_elements_photostress_saturates)
{
    /* photostress with n_z = 1, n_s = 2 and the lit part [0.5 L, L] (one interior node:
     * it can sit on one lit edge only; L is the other).  At saturation the state is
     * uniform through the thickness, so one layer is exact: N = -EA <eps_bar>_S gives
     * stress = E C_ch (lit_to - lit_from) (1 - u) + thermal rest, with u the unbleached
     * fraction of the exact bleaching solution (the layer update is exact in z, so u is
     * the same for any n_z) after the lit time t_on. */
    lce_params p;
    load(&p, "photostress");
    set(&p, "decay=off");   /* the exact bleaching solution has no relaxation */
    set(&p, "n_s=2");
    set(&p, "n_z=1");
    set(&p, "lit_from=0.5");
    set(&p, "lit_to=1");
    set(&p, "adapt=off");
    set(&p, "dt=0.1");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(run_to(s, p.t_end, NULL, NULL), LCE_OK);
    ck_assert(state_finite(s));
    double t_on = 0.0;
    for (double t = 0; t < p.t_end - 1e-9; t += p.pulse_on + p.pulse_off) t_on += fmin(p.pulse_on, p.t_end - t);
    double u = unbleached_exact(p.Gamma * p.J * t_on, p.h / p.d);
    double sat = p.E * p.C_ch * (p.lit_to - p.lit_from);
    double sigma = s->rod->fx[0] / lce_area(&p);
    double dT = s->ht->T_n[1] - p.T_env;   /* element 1 (lit) */
    double pred = sat * (1.0 - u) + p.E * p.C_th * dT * (p.lit_to - p.lit_from);
    fprintf(stderr, "n_z=1 n_s=2 photostress: stress %.8g Pa, E C_ch dlit %.8g, unbleached %.3e, "
            "T - T_env %.3e K, rel. error vs prediction %.2e, kappa_s %.3e\n",
            sigma, sat, u, dT, fabs(sigma - pred) / sat, fabs(s->kap_cs[1]));
    ck_assert_double_eq(s->kap_cs[0], 0.0);
    ck_assert_double_eq(s->kap_cs[1], 0.0);
    /* the one-layer exactness makes the prediction exact up to the rod's rounding */
    ck_assert_msg(fabs(sigma - pred) <= 1e-6 * sat, "stress %.9g vs %.9g", sigma, pred);
    /* and it is the saturation value to the bleaching left (1e-4) */
    ck_assert_msg(fabs(sigma - sat) <= 1e-3 * sat, "stress %.9g vs saturation %.9g", sigma, sat);
    lce_split_free(s);
}
END_TEST

START_TEST(two_elements_default_photostress_sees_the_light)
{
    /* The default photostress lit part [0.45, 0.60] with n_s = 2: only one interior
     * node, so one element would be partly lit (the mesh contract says none is).  The
     * run is refused with a located message naming n_s; with n_s = 3 both edges get
     * nodes and the beam saturates at E C_ch (lit_to - lit_from). */
    lce_params p;
    char err[512];
    load(&p, "photostress");
    set(&p, "decay=off");   /* saturation at n_c = 1: no relaxation */
    set(&p, "n_s=2");
    ck_assert_int_eq(lce_mesh_validate(&p, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "--set: key 'n_s': ") == err, "%s", err);
    ck_assert_ptr_null(lce_split_alloc(&p, NULL));
    set(&p, "n_s=3");
    set(&p, "n_z=1");
    set(&p, "adapt=off");
    set(&p, "dt=0.1");
    ck_assert_int_eq(lce_mesh_validate(&p, err, sizeof err), LCE_OK);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(run_to(s, p.t_end, NULL, NULL), LCE_OK);
    double sat = p.E * p.C_ch * (p.lit_to - p.lit_from);
    double sigma = s->rod->fx[0] / lce_area(&p);
    ck_assert_msg(fabs(sigma - sat) <= 1e-3 * sat, "stress %.9g vs saturation %.9g", sigma, sat);
    lce_split_free(s);
}
END_TEST

/* ---- A4: dt = 10 s in photostress ---------------------------------------------------- */

/* Read column 0 (t) and column `col` of DIR/history.tsv; returns the row count. */
static int read_history(const char *dir, int col, double *t, double *v, int max)
{
    char path[512], line[8192];
    snprintf(path, sizeof path, "%s/history.tsv", dir);
    FILE *f = fopen(path, "r");
    ck_assert_msg(f != NULL, "no %s", path);
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        ck_assert_int_lt(n, max);
        char *q = line;
        for (int c = 0; c <= col; c++) {
            char *e;
            double x = strtod(q, &e);
            ck_assert_ptr_ne(e, q);
            if (c == 0) t[n] = x;
            if (c == col) v[n] = x;
            q = e;
        }
        n++;
    }
    fclose(f);
    return n;
}

static double photostress_run(const char *dt, const char *adapt, int check_switches)
{
    lce_params p;
    load(&p, "photostress");
    set(&p, "n_s=12");
    set(&p, "n_z=8");
    set(&p, "t_end=30");
    set(&p, "dt_out=100");   /* rows only at the switches and the end */
    char kv[64];
    snprintf(kv, sizeof kv, "dt=%s", dt);
    set(&p, kv);
    snprintf(kv, sizeof kv, "adapt=%s", adapt);
    set(&p, kv);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    double sigma = s->rod->fx[0] / lce_area(&p);
    if (check_switches) {
        static double t[4096], v[4096];
        int n = read_history(tmpdir, 3, t, v, 4096);
        double P = p.pulse_on + p.pulse_off;
        int k_max = (int)floor(p.t_end / P + 1e-9), found = 0, missing = 0;
        for (int k = 0; k <= k_max; k++) {
            for (int e = 0; e < 2; e++) {
                double ts = k * P + (e ? p.pulse_on : 0.0);
                if (ts <= 0.0 || ts > p.t_end + 1e-9) continue;
                int hit = 0;
                for (int r = 0; r < n; r++) if (fabs(t[r] - ts) <= 1e-9) hit = 1;
                if (hit) found++; else { missing++; fprintf(stderr, "no history row at switch %.9g\n", ts); }
            }
        }
        fprintf(stderr, "photostress dt=%s adapt=%s: %d rows, %d switch rows, %ld steps, stress %.9g Pa\n",
                dt, adapt, n, found, s->st.steps, sigma);
        ck_assert_int_eq(missing, 0);
        ck_assert_int_eq(found, 2 * k_max);   /* 0.2, 1.2, 1.4, ..., 28.8, 29, 30 */
        /* the rows at the switches are all there is besides t = 0: no step crossed one */
        ck_assert_int_eq(n, 1 + found);
        /* a step never straddles a pulse: at least two per period */
        ck_assert(s->st.steps >= 2 * k_max);
    }
    rm_tmp();
    lce_split_free(s);
    return sigma;
}

START_TEST(photostress_dt_10_lands_on_every_switch)
{
    double ref = photostress_run("0.05", "off", 0);
    double big = photostress_run("10", "off", 1);
    double big_ad = photostress_run("10", "on", 1);
    fprintf(stderr, "photostress at 30 s: dt=0.05 %.9g, dt=10 fixed %.9g (rel %.2e), dt=10 adaptive %.9g (rel %.2e)\n",
            ref, big, fabs(big - ref) / ref, big_ad, fabs(big_ad - ref) / ref);
    /* photochemistry is exact for constant light, the lumped heat exact in time, the rod
     * quasi-static: one step per pulse and per dark phase loses only the trapezoid of a
     * small theta (measured 8e-6 fixed, 2e-6 adaptive; bound 1e-4) */
    ck_assert_double_gt(ref, 0.0);
    ck_assert_msg(fabs(big - ref) <= 1e-4 * ref, "dt=10 %.9g vs dt=0.05 %.9g", big, ref);
    ck_assert_msg(fabs(big_ad - ref) <= 1e-4 * ref, "dt=10 adaptive %.9g vs dt=0.05 %.9g", big_ad, ref);
}
END_TEST

/* ---- A5: bend with C_ch = 3e-2: curls past pi/2 ---------------------------------------- */

typedef struct {
    double max_tip_th, t_max;
    int bottom_lit_steps;     /* steps with the last cross-section lit from below */
    double max_reach, max_Eel;
    int finite;
} curl_ctx;

static void curl_probe(const lce_split *s, void *vctx)
{
    curl_ctx *c = vctx;
    double th = s->rod->theta[s->n_s];
    if (th > c->max_tip_th) { c->max_tip_th = th; c->t_max = s->t; }
    if (s->face1[s->n_s - 1] < 0) c->bottom_lit_steps++;
    c->max_reach = fmax(c->max_reach, max_reach(s));
    c->max_Eel = fmax(c->max_Eel, fabs(s->rod->E_el));
    if (!state_finite(s)) c->finite = 0;
}

START_TEST(bend_curls_past_half_pi_and_the_lit_face_flips)
{
    lce_params p;
    load(&p, "bend");
    set(&p, "C_ch=3e-2");
    set(&p, "n_s=16");
    set(&p, "n_z=8");
    set(&p, "adapt=off");
    set(&p, "dt=0.1");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    curl_ctx c = {-INFINITY, 0, 0, 0, 0, 1};
    ck_assert_int_eq(run_to(s, 30.0, curl_probe, &c), LCE_OK);
    double th_end = s->rod->theta[s->n_s];
    double nbar = 0.0;
    for (int k = 0; k < s->n_s * s->n_z; k++) nbar += s->ph->nc0[k];
    nbar /= s->n_s * s->n_z;
    fprintf(stderr, "C_ch=3e-2: max tip theta %.4f rad at %.2f s, %d steps with the tip lit from below, "
            "max |r|/S %.6f, max |E_el| %.3e J, tip theta at 30 s %.4f, n_c avg %.5f\n",
            c.max_tip_th, c.t_max, c.bottom_lit_steps, c.max_reach, c.max_Eel, th_end, nbar);
    ck_assert(c.finite);
    ck_assert_double_gt(c.max_tip_th, LCE_PI / 2);
    /* past pi/2 the light reaches the tip through the bottom face */
    ck_assert_int_gt(c.bottom_lit_steps, 0);
    /* a free beam under spontaneous strain alone carries no stress: E_el ~ 0, and no node
     * is farther from the clamp than its arc length (strains ~ C_ch <= 3%) */
    ck_assert_double_le(c.max_reach, 1.0 + 1e-9);
    ck_assert_double_lt(c.max_Eel, 1e-6 * p.E * lce_inertia(&p) / p.L);
    /* n_c saturates through the thickness and the beam straightens again */
    ck_assert_double_gt(nbar, 0.99);
    ck_assert_double_lt(fabs(th_end), 0.02 * c.max_tip_th);
    lce_split_free(s);
}
END_TEST

/* ---- A6: alpha = pi/2 on a nearly straight beam ---------------------------------------- */

typedef struct {
    int last_face, flips;
    double E_max, max_reach, max_abs_y;
    int finite;
} graze_ctx;

static void graze_probe(const lce_split *s, void *vctx)
{
    graze_ctx *c = vctx;
    int f = s->face1[s->n_s - 1];
    if (c->last_face && f != c->last_face) c->flips++;
    c->last_face = f;
    double E = s->rod->E_kin + s->rod->E_el + s->rod->E_grav;
    c->E_max = fmax(c->E_max, E);
    c->max_reach = fmax(c->max_reach, max_reach(s));
    c->max_abs_y = fmax(c->max_abs_y, fabs(s->rod->y[s->n_s]));
    if (!state_finite(s) || !isfinite(E)) c->finite = 0;
}

START_TEST(grazing_light_flips_every_half_period_energy_bounded)
{
    lce_params p;
    load(&p, "oscill");
    set(&p, "alpha=1.5707963267948966");
    set(&p, "tip_angle0=-1e-3");
    set(&p, "n_s=12");
    set(&p, "n_z=6");
    set(&p, "adapt=off");
    set(&p, "dt=5e-4");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    graze_ctx c = {0, 0, 0, 0, 0, 1};
    const double t_end = 1.0;
    ck_assert_int_eq(run_to(s, t_end, graze_probe, &c), LCE_OK);
    /* energy scale: the beam bent uniformly by the largest spontaneous curvature one
     * face's contraction can make, kappa = (A/I) C_ch h/4 = 3 C_ch/h */
    double EI = p.E * lce_inertia(&p), kmax = 3.0 * p.C_ch / p.h;
    double E_cap = 0.5 * EI * kmax * kmax * p.L;
    /* first bending mode, for the expected number of flips */
    double f1 = 1.8751 * 1.8751 / (2 * LCE_PI) * sqrt(EI / (p.rho * lce_area(&p))) / (p.L * p.L);
    fprintf(stderr, "alpha=pi/2, tip_angle0=-1e-3: %d face flips at the tip in %.2g s (2 f1 t = %.1f), "
            "E_max %.3e J (cap %.3e), max |r|/S %.6f, max |tip_y| %.3e m\n",
            c.flips, t_end, 2 * f1 * t_end, c.E_max, E_cap, c.max_reach, c.max_abs_y);
    ck_assert(c.finite);
    /* the tip crosses the light direction twice a period: about 2 f1 t flips */
    ck_assert_int_ge(c.flips, (int)(1.0 * f1 * t_end));
    ck_assert_double_gt(c.E_max, 0.0);
    ck_assert_double_lt(c.E_max, E_cap);
    ck_assert_double_le(c.max_reach, 1.0 + 1e-6);
    lce_split_free(s);
}
END_TEST

/* ---- A7: tip_angle0 = 1.5 rad in the dark ---------------------------------------------- */

typedef struct { double E_min, E_max, max_reach, min_tip_th, max_tip_th; int finite; } dark_ctx;

static void dark_probe(const lce_split *s, void *vctx)
{
    dark_ctx *c = vctx;
    double E = s->rod->E_kin + s->rod->E_el + s->rod->E_grav;
    c->E_min = fmin(c->E_min, E);
    c->E_max = fmax(c->E_max, E);
    c->max_reach = fmax(c->max_reach, max_reach(s));
    c->min_tip_th = fmin(c->min_tip_th, s->rod->theta[s->n_s]);
    c->max_tip_th = fmax(c->max_tip_th, s->rod->theta[s->n_s]);
    if (!state_finite(s)) c->finite = 0;
}

START_TEST(large_initial_arc_in_the_dark_conserves_energy)
{
    lce_params p;
    load(&p, "oscill");
    set(&p, "rho_inf=1");   /* the energy-conserving step */
    set(&p, "tip_angle0=1.5");
    set(&p, "J=0");
    set(&p, "n_s=12");
    set(&p, "n_z=4");
    set(&p, "adapt=off");
    set(&p, "dt=2.5e-4");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    /* the released arc: E_el = EI/2 (1.5/L)^2 L */
    double EI = p.E * lce_inertia(&p), E_arc = 0.5 * EI * 1.5 * 1.5 / p.L;
    dark_ctx c = {INFINITY, -INFINITY, 0, INFINITY, -INFINITY, 1};
    ck_assert_int_eq(run_to(s, 0.1, dark_probe, &c), LCE_OK);
    double drift = (c.E_max - c.E_min) / c.E_max;
    fprintf(stderr, "tip_angle0=1.5, dark: arc energy %.9e J, E in [%.9e, %.9e], relative drift %.2e, "
            "tip theta in [%.3f, %.3f], max |r|/S %.6f\n",
            E_arc, c.E_min, c.E_max, drift, c.min_tip_th, c.max_tip_th, c.max_reach);
    ck_assert(c.finite);
    /* the energy is the released arc's (the discrete arc is exact: uniform curvature) */
    ck_assert_double_eq_tol(c.E_min, E_arc, 1e-9 * E_arc);
    /* no damping, no light: the energy-conserving Newmark keeps the energy to the Newton
     * tolerance */
    ck_assert_double_lt(drift, 1e-6);
    /* it swings: the tip passes through straight and beyond within 0.1 s (~2 periods) */
    ck_assert_double_lt(c.min_tip_th, 0.0);
    /* bounded by L from the clamp: no node farther than its arc length times the largest
     * stretch the energy allows, EA/2 eps^2 dS_min <= E (the snap of the arc into the
     * straight line launches axial waves with eps ~ v/c ~ 1e-4: measured, not zero) */
    double ds_min = INFINITY;
    for (int e = 0; e < s->n_s; e++) ds_min = fmin(ds_min, s->S[e + 1] - s->S[e]);
    double eps_cap = sqrt(2.0 * c.E_max / (p.E * lce_area(&p) * ds_min));
    fprintf(stderr, "tip_angle0=1.5, dark: stretch cap from the energy %.3e, reach - 1 = %.3e\n", eps_cap,
            c.max_reach - 1.0);
    ck_assert_double_le(c.max_reach, 1.0 + eps_cap);
    ck_assert_double_le(c.max_reach, 1.0 + 1e-3);
    lce_split_free(s);
}
END_TEST

START_TEST(released_arc_has_its_energy_at_t0)
{
    /* The state at t = 0 (the first history row) is the arc at rest with n_c = 0, i.e.
     * kappa_s = 0: E_el = EI/2 (tip_angle0/L)^2 L, the energy the dark run conserves.
     * (Until 12f0d26 lce_rod_alloc took the arc's own curvature as the spontaneous one:
     * E_el(t = 0) = 9e-40 J, and the energy jumped to E_arc at the first step.) */
    lce_params p;
    load(&p, "oscill");
    set(&p, "rho_inf=1");   /* the energy-conserving step */
    set(&p, "tip_angle0=1.5");
    set(&p, "J=0");
    set(&p, "n_s=12");
    set(&p, "n_z=4");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    double EI = p.E * lce_inertia(&p), E_arc = 0.5 * EI * 1.5 * 1.5 / p.L;
    ck_assert_msg(fabs(s->rod->E_el - E_arc) <= 1e-9 * E_arc, "E_el(t=0) %.6g J vs the arc's %.6g J",
                  s->rod->E_el, E_arc);
    lce_split_free(s);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("hard");
    TCase *tc = tcase_create("hard");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, intensity_1e6_saturates_as_exact_bleaching_and_T_is_bounded);
    tcase_add_test(tc, thick_beam_bends_thermally_toward_the_light);
    tcase_add_test(tc, one_layer_two_elements_bend_stays_straight);
    tcase_add_test(tc, one_layer_two_elements_photostress_saturates);
    tcase_add_test(tc, two_elements_default_photostress_sees_the_light);
    tcase_add_test(tc, photostress_dt_10_lands_on_every_switch);
    tcase_add_test(tc, bend_curls_past_half_pi_and_the_lit_face_flips);
    tcase_add_test(tc, grazing_light_flips_every_half_period_energy_bounded);
    tcase_add_test(tc, large_initial_arc_in_the_dark_conserves_energy);
    tcase_add_test(tc, released_arc_has_its_energy_at_t0);
    suite_add_tcase(su, tc);
    return check_run(su);
}
