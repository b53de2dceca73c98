/* test_shade.c -- self-shadowing (shadow = on, light_shade.c): the shading function on
 * prescribed shapes with known shadows (straight beams at every angle, grazing light
 * along the axis included; a semicircle under light from above; a U-hook whose returning
 * arm shades its first arm under oblique light, shadow edge known exactly), and in the
 * coupled solver: bit-identical to shadow = off wherever the beam cannot shade itself,
 * the curled bend case (C_ch = 3e-2) where it does, the staggered iteration's
 * convergence there, no allocation in the time loop.  Measured numbers on stderr. */
#include <check.h>
#include <malloc.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "light.h"
#include "util_check.h"
#include "util_scene.h"

#define PI 3.14159265358979323846
#define NE_MAX 512
#define NV_MAX (2 * NE_MAX + 1)

/* A prescribed shape: vertices at the element ends and midpoints, one section per
 * element (its share the element).  shape(S, ctx, &x, &y, &th). */
typedef void (*shape_fn)(double S, const void *ctx, double *x, double *y, double *th);
typedef struct {
    int ne, nv;
    double L;
    double S[NV_MAX], x[NV_MAX], y[NV_MAX], th[NV_MAX];
    double a[NE_MAX], b[NE_MAX], frac[NE_MAX];
} poly_t;

static int shade_shape(poly_t *g, const lce_params *p, int ne, double L, shape_fn f, const void *ctx)
{
    ck_assert_int_le(ne, NE_MAX);
    g->ne = ne;
    g->nv = 2 * ne + 1;
    g->L = L;
    for (int j = 0; j < g->nv; j++) {
        g->S[j] = L * j / (2.0 * ne);
        f(g->S[j], ctx, &g->x[j], &g->y[j], &g->th[j]);
    }
    for (int e = 0; e < ne; e++) {
        g->a[e] = g->S[2 * e];
        g->b[e] = g->S[2 * e + 2];
    }
    int rc;
    lce_shade *w = lce_light_shade_alloc(g->nv, &rc);
    ck_assert_ptr_nonnull(w);
    int ns = lce_light_shade(w, p, g->nv, g->S, g->x, g->y, g->th, ne, g->a, g->b, g->frac);
    /* a pure function of the shape: the same answer again from the same workspace */
    double again[NE_MAX];
    ck_assert_int_eq(lce_light_shade(w, p, g->nv, g->S, g->x, g->y, g->th, ne, g->a, g->b, again), ns);
    ck_assert(memcmp(again, g->frac, (size_t)ne * sizeof(double)) == 0);
    lce_light_shade_free(w);
    return ns;
}

static double lit_length(const poly_t *g)
{
    double l = 0.0;
    for (int e = 0; e < g->ne; e++) l += g->frac[e] * (g->b[e] - g->a[e]);
    return l;
}

/* ---- straight beams ------------------------------------------------------------------ */

typedef struct { double th, x0, y0; } line_t;

static void line_shape(double S, const void *ctx, double *x, double *y, double *th)
{
    const line_t *l = ctx;
    *x = l->x0 + S * cos(l->th);
    *y = l->y0 + S * sin(l->th);
    *th = l->th;
}

static void vertical_shape(double S, const void *ctx, double *x, double *y, double *th)
{
    (void)ctx;
    *x = 0.0;          /* exactly along the light from above: xi = x is constant */
    *y = S;
    *th = PI / 2;
}

START_TEST(straight_beam_is_never_shaded)
{
    lce_params p;
    lce_params_defaults(&p);
    const double alphas[] = {0.0, PI / 2, -PI / 2, 1.2, -0.7, PI, 2.0 * PI / 3};
    const double ths[] = {0.0, 0.3, -1.0, PI / 2, 2.5, -PI / 2, PI};
    poly_t g;
    int n = 0;
    for (size_t i = 0; i < sizeof alphas / sizeof alphas[0]; i++)
        for (size_t k = 0; k < sizeof ths / sizeof ths[0]; k++) {
            p.alpha = alphas[i];
            line_t l = {ths[k], 1e-3, -2e-3};
            ck_assert_int_eq(shade_shape(&g, &p, 20, p.L, line_shape, &l), 0);
            for (int e = 0; e < g.ne; e++) ck_assert(g.frac[e] == 1.0);
            n++;
        }
    /* lit exactly along its own axis: light from the right on the horizontal beam
     * (c = cos(pi/2) = 6e-17 > 0: the top face, the ray parallel to the centre line h/2
     * off it), and from above on a vertical beam with xi exactly constant, which takes
     * the full ray test: the ray from the face point runs h/2 beside the beam, never
     * across it.  A straight beam does not shade itself. */
    p.alpha = PI / 2;
    line_t flat = {0.0, 0.0, 0.0};
    ck_assert_int_eq(shade_shape(&g, &p, 20, p.L, line_shape, &flat), 0);
    p.alpha = 0.0;
    ck_assert_int_eq(shade_shape(&g, &p, 20, p.L, vertical_shape, NULL), 0);
    for (int e = 0; e < g.ne; e++) ck_assert(g.frac[e] == 1.0);
    fprintf(stderr, "straight beams: %d angle pairs + 2 grazing cases, every share lit (1.0 exactly)\n", n);
}
END_TEST

/* ---- semicircle under light from above ----------------------------------------------- */

typedef struct { double R, sgn; } circ_t;

/* Clamped at the origin, tangent along +x, curling up (sgn = +1) or down (-1). */
static void semicircle(double S, const void *ctx, double *x, double *y, double *th)
{
    const circ_t *c = ctx;
    double ph = S / c->R;
    *x = c->R * sin(ph);
    *y = c->sgn * c->R * (1.0 - cos(ph));
    *th = c->sgn * ph;
}

START_TEST(semicircle_from_above_shades_the_geometric_set)
{
    /* Curling up: every point before the top of the arc's turn (phi < pi/2) has its top
     * (inner) face lit, and the ray straight up meets the upper half of the arc; points
     * past pi/2 are lit on the outer face with nothing above.  Shaded set: S < L/2.
     * Curling down: the mirror -- the lower half (S > L/2) is lit on its inner face
     * from above and lies under the first half.  Every section share wholly inside a
     * region must be exactly 0 or 1; the lit length may miss L/2 only by the section
     * spacing (the chords next to a face point are its own, so the near shadow at
     * grazing is not seen there). */
    lce_params p;
    lce_params_defaults(&p);
    p.alpha = 0.0;
    const double L = p.L;
    const int nes[] = {16, 32, 64, 128};
    for (int sg = 0; sg < 2; sg++) {
        circ_t c = {L / PI, sg == 0 ? 1.0 : -1.0};
        for (size_t k = 0; k < sizeof nes / sizeof nes[0]; k++) {
            poly_t g;
            int ns = shade_shape(&g, &p, nes[k], L, semicircle, &c);
            const double dS = L / nes[k];
            int wrong = 0;
            for (int e = 0; e < g.ne; e++) {
                int first_half = g.b[e] <= 0.5 * L - 2.0 * dS, second = g.a[e] >= 0.5 * L + 2.0 * dS;
                double want = sg == 0 ? (first_half ? 0.0 : second ? 1.0 : -1.0)
                                      : (first_half ? 1.0 : second ? 0.0 : -1.0);
                /* 1e-9: the ray from S = 0 passes exactly through the free end (x = 0,
                 * y = 2R), an edge of measure zero that the bisection puts within
                 * 1e-10 of the share (measured 2.9e-11 at 16 sections) */
                if (want >= 0.0 && fabs(g.frac[e] - want) > 1e-9) {
                    wrong++;
                    fprintf(stderr, "share %d [%g, %g]: %.3e, want %g\n", e, g.a[e], g.b[e], g.frac[e], want);
                }
            }
            double err = lit_length(&g) - 0.5 * L;
            fprintf(stderr, "semicircle curling %s, %3d sections: %d shaded, lit length - L/2 = %+.3e m = %+.3f "
                    "section spacings, %d wrong shares away from the edge\n",
                    sg == 0 ? "up  " : "down", nes[k], ns, err, err / dS, wrong);
            ck_assert_int_eq(wrong, 0);
            ck_assert_double_le(fabs(err), dS);
            ck_assert_int_ge(ns, nes[k] / 2 - 2);
        }
    }
}
END_TEST

/* ---- overhang: a U-hook, the returning arm shades the first one -------------------- */

typedef struct { double a, R, b; } hook_t;

/* First arm along +x for S in [0, a], a half turn of radius R up and back, the second
 * arm along -x at height 2R for a length b. */
static void hook_shape(double S, const void *ctx, double *x, double *y, double *th)
{
    const hook_t *k = ctx;
    if (S <= k->a) {
        *x = S; *y = 0.0; *th = 0.0;
    } else if (S <= k->a + PI * k->R) {
        double ph = (S - k->a) / k->R;
        *x = k->a + k->R * sin(ph);
        *y = k->R * (1.0 - cos(ph));
        *th = ph;
    } else {
        double s = S - k->a - PI * k->R;
        *x = k->a - s; *y = 2.0 * k->R; *th = PI;
    }
}

START_TEST(overhang_later_arm_shades_earlier_arm_obliquely)
{
    /* Light from the upper left, alpha = -0.3: the ray from the first arm's top face at
     * (x, h/2) reaches the height 2R of the second arm at x - (2R - h/2) tan 0.3; it is
     * blocked when that lies over the second arm, x - (2R - h/2) tan 0.3 >= a - b.  So the
     * first arm is dark from x_e = a - b + (2R - h/2) tan 0.3 to the turn at x = a and lit
     * before: the edge is cast by the second arm's free end, a vertex of the polyline, so
     * it is exact, and the share holding it is lit over exactly (x_e - a_i)/share. */
    lce_params p;
    lce_params_defaults(&p);
    p.alpha = -0.3;
    hook_t k = {2.0e-3, 0.5e-3, 1.5e-3};
    const double L = k.a + PI * k.R + k.b;
    const int ne = 64;
    static poly_t g;
    int ns = shade_shape(&g, &p, ne, L, hook_shape, &k);
    const double xe = k.a - k.b + (2.0 * k.R - 0.5 * p.h) * tan(0.3), dS = L / ne;
    double max_err = 0.0;
    int wrong = 0;
    for (int e = 0; e < ne && g.b[e] <= k.a; e++) {
        double want = g.b[e] <= xe ? 1.0 : g.a[e] >= xe ? 0.0 : (xe - g.a[e]) / dS;
        double err = fabs(g.frac[e] - want);
        if ((want == 0.0 || want == 1.0) && err != 0.0) wrong++;
        max_err = fmax(max_err, err);
    }
    /* nothing stands above the second arm */
    for (int e = 0; e < ne; e++)
        if (g.a[e] >= k.a + PI * k.R) ck_assert(g.frac[e] == 1.0);
    /* the edge follows the shape continuously: a longer second arm moves it left by as much */
    const double db = 0.25 * dS;
    hook_t k2 = {k.a, k.R, k.b + db};
    static poly_t g2;
    shade_shape(&g2, &p, ne, L + db, hook_shape, &k2);
    double lit1 = 0.0, lit2 = 0.0;   /* lit length of the first arm */
    for (int e = 0; e < ne && g.b[e] <= k.a; e++) lit1 += g.frac[e] * (g.b[e] - g.a[e]);
    for (int e = 0; e < ne && g2.b[e] <= k.a; e++) lit2 += g2.frac[e] * (g2.b[e] - g2.a[e]);
    fprintf(stderr, "U-hook, alpha = -0.3: %d of %d shares shaded; first arm dark from x_e = %.9e m: "
            "share error max %.3e, %d wrong; second arm longer by 0.25 dS = %.4e m: first arm's lit "
            "length %.9e -> %.9e m (change %.6e m)\n",
            ns, ne, xe, max_err, wrong, db, lit1, lit2, lit2 - lit1);
    ck_assert_int_eq(wrong, 0);
    ck_assert_double_le(max_err, 1e-9);
    ck_assert_double_le(fabs((lit2 - lit1) + db), 1e-9 * dS);
    /* a point (the probe): lit before the edge, dark after it */
    int rc;
    lce_shade *w = lce_light_shade_alloc(g.nv, &rc);
    double pa[2] = {0.5 * xe, 0.5 * (xe + k.a)}, fr[2];
    lce_light_shade(w, &p, g.nv, g.S, g.x, g.y, g.th, 2, pa, pa, fr);
    ck_assert(fr[0] == 1.0 && fr[1] == 0.0);
    ck_assert_int_eq(lce_light_shade(w, &p, g.nv + 1, g.S, g.x, g.y, g.th, 2, pa, pa, fr), LCE_EARG);
    lce_light_shade_free(w);
    ck_assert_ptr_null(lce_light_shade_alloc(1, &rc));
    ck_assert_int_eq(rc, LCE_EARG);
}
END_TEST

/* ---- coupled: bit-identical where no shadow can fall --------------------------------- */

static void fnv(uint64_t *h, const void *data, size_t n)
{
    const unsigned char *c = data;
    for (size_t i = 0; i < n; i++) *h = (*h ^ c[i]) * 1099511628211ULL;
}

typedef struct { uint64_t h; long shaded; } hash_ctx;

static void hash_probe(const lce_split *s, void *vctx)
{
    hash_ctx *c = vctx;
    const int n1 = s->n_s + 1;
    fnv(&c->h, s->rod->x, (size_t)n1 * sizeof(double));
    fnv(&c->h, s->rod->y, (size_t)n1 * sizeof(double));
    fnv(&c->h, s->rod->theta, (size_t)n1 * sizeof(double));
    fnv(&c->h, s->ph->nc0, (size_t)s->n_all * s->n_z * sizeof(double));
    if (s->ht) fnv(&c->h, s->ht->T_n, (size_t)s->n_all * s->n_z * sizeof(double));
    fnv(&c->h, s->Js1, (size_t)s->n_all * sizeof(double));
}

static uint64_t run_hash(const char *scene, const char *const *extra, const char *shadow,
                         double t_end, long *shaded)
{
    lce_params p;
    load(&p, scene);
    for (int i = 0; extra[i]; i++) set(&p, extra[i]);
    set(&p, shadow);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    hash_ctx c = {1469598103934665603ULL, 0};
    ck_assert_int_eq(run_to(s, t_end, hash_probe, &c), LCE_OK);
    lce_split_stats st;
    lce_split_get_stats(s, &st);
    *shaded = st.shaded_steps;
    lce_split_free(s);
    return c.h;
}

START_TEST(no_shadow_possible_bit_identical)
{
    /* photostress and bend never turn the lit face (|theta + alpha| < pi/2 everywhere),
     * the straight beam of oscill lit along its axis neither: every step's state and
     * light bit for bit as with shadow = off. */
    const char *none[] = {NULL};
    const char *graze[] = {"tip_angle0=0", "alpha=1.5707963267948966", NULL};
    const char *bend[] = {"adapt=off", NULL};
    struct { const char *scene; const char *const *extra; double t_end; } c[] = {
        {"photostress", none, 150.0}, {"bend", bend, 30.0}, {"oscill", graze, 2.0}};
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        long sh_off, sh_on;
        uint64_t h0 = run_hash(c[k].scene, c[k].extra, "shadow=off", c[k].t_end, &sh_off);
        uint64_t h1 = run_hash(c[k].scene, c[k].extra, "shadow=on", c[k].t_end, &sh_on);
        fprintf(stderr, "%s%s to %g s: state hash off %016llx on %016llx, shaded steps %ld\n", c[k].scene,
                k == 2 ? " (straight, alpha = pi/2)" : "", c[k].t_end, (unsigned long long)h0,
                (unsigned long long)h1, sh_on);
        ck_assert(h0 == h1);
        ck_assert_int_eq(sh_on, 0);
    }
}
END_TEST

/* ---- coupled: the curled bend, where shading changes the answer ---------------------- */

typedef struct {
    int n;
    double t[512], x[512], y[512], th[512];
    int shaded_unturned;       /* states shaded although no section turned past pi/2 */
    int first_shade;           /* index of the first shaded state, -1: none */
    long last;                 /* shaded_steps at the previous state */
} curl_hist;

static void curl_probe(const lce_split *s, void *vctx)
{
    curl_hist *c = vctx;
    if (c->n >= 512) return;
    int k = c->n++;
    c->t[k] = s->t;
    c->x[k] = s->rod->x[s->n_s];
    c->y[k] = s->rod->y[s->n_s];
    c->th[k] = s->rod->theta[s->n_s];
    if (!s->shd) return;
    lce_split_stats st;
    lce_split_get_stats(s, &st);
    if (st.shaded_steps > c->last) {   /* this state is shaded: the lit face must turn somewhere */
        double thmax = -INFINITY;
        for (int i = 0; i <= s->n_s; i++) thmax = fmax(thmax, s->rod->theta[i] + s->p->alpha);
        if (!(thmax > PI / 2)) c->shaded_unturned++;
        if (c->first_shade < 0) c->first_shade = k;
        c->last = st.shaded_steps;
    }
}

static void run_curl(int n_s, const char *shadow, curl_hist *h, lce_split_stats *st)
{
    lce_params p;
    load(&p, "bend");
    const char *kv[] = {"C_ch=3e-2", "quad_s=1", "n_z=8", "adapt=off", "dt=0.1"};
    for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++) set(&p, kv[i]);
    char ns[32];
    snprintf(ns, sizeof ns, "n_s=%d", n_s);
    set(&p, ns);
    set(&p, shadow);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    memset(h, 0, sizeof *h);
    h->first_shade = -1;
    ck_assert_int_eq(run_to(s, 30.0, curl_probe, h), LCE_OK);
    lce_split_get_stats(s, st);
    lce_split_free(s);
}

START_TEST(curled_bend_shadow_changes_the_answer)
{
    /* bend with C_ch = 3e-2 curls past pi/2 under light from above: the curled end
     * overhangs the part just before the turn, whose top face then stays dark, bleaches
     * later and keeps the beam curled longer. */
    static curl_hist off, on, on2;
    lce_split_stats so, sn, sn2;
    run_curl(16, "shadow=off", &off, &so);
    run_curl(16, "shadow=on", &on, &sn);
    run_curl(32, "shadow=on", &on2, &sn2);
    ck_assert_int_eq(off.n, on.n);
    double dmax = 0.0, tmax = 0.0, d10 = 0.0, conv10 = 0.0, thmax_off = 0.0, thmax_on = 0.0;
    for (int k = 0; k < off.n; k++) {
        double d = hypot(on.x[k] - off.x[k], on.y[k] - off.y[k]);
        if (d > dmax) { dmax = d; tmax = on.t[k]; }
        if (fabs(on.t[k] - 10.0) < 1e-9) {
            d10 = d;
            conv10 = hypot(on.x[k] - on2.x[k], on.y[k] - on2.y[k]);
        }
        thmax_off = fmax(thmax_off, off.th[k]);
        thmax_on = fmax(thmax_on, on.th[k]);
    }
    const double L = 5e-3;
    double it_off = (double)so.split_iters / so.steps, it_on = (double)sn.split_iters / sn.steps;
    fprintf(stderr, "curled bend (C_ch = 3e-2, n_s = 16): tip shadow on - off: max %.4e m = %.4f L at t = %.2f s, "
            "%.4e m at 10 s (n_s = 16 vs 32 with shadow: %.2e m); max tip angle off %.4f, on %.4f rad; "
            "first shadow at t = %.1f s (tip angle %.3f rad); %ld of %ld steps shaded, largest shaded share "
            "of the lit length %.3f; split iterations per step off %.3f, on %.3f (max %d, %d)\n",
            dmax, dmax / L, tmax, d10, conv10, thmax_off, thmax_on,
            on.first_shade >= 0 ? on.t[on.first_shade] : -1.0,
            on.first_shade >= 0 ? on.th[on.first_shade] : 0.0, sn.shaded_steps, sn.steps,
            sn.shaded_max, it_off, it_on, so.split_iters_max, sn.split_iters_max);
    /* a shadow needs the lit face to turn somewhere (here: theta past pi/2) */
    ck_assert_int_eq(on.shaded_unturned, 0);
    ck_assert_int_ge(on.first_shade, 0);
    ck_assert_double_gt(on.th[on.first_shade], PI / 2);
    /* the effect (measured 0.226 L at 15.9 s) is physical, not the mesh's: n_s = 16 and
     * 32 agree to 1.3e-6 m where the effect is 5.3e-4 m */
    ck_assert_double_gt(dmax, 0.15 * L);
    ck_assert_double_lt(dmax, 0.30 * L);
    ck_assert_double_lt(conv10, 2e-2 * d10);
    /* less curl early (the shaded part stops bending), slower straightening later */
    ck_assert_double_lt(thmax_on, thmax_off);
    ck_assert_double_gt(on.th[159], off.th[159]);   /* t = 16 s */
    /* the staggered iteration converges as without shadow: no chatter */
    ck_assert_int_le(sn.split_iters_max, so.split_iters_max + 1);
    ck_assert_double_le(it_on, 1.1 * it_off);
    ck_assert_int_eq(sn.rejected_steps, 0);
}
END_TEST

/* ---- coupled: oblique light, a later part of the beam shades an earlier one ------------ */

#define SUB 16   /* independent caster: points per element */

typedef struct {
    int shaded_states;    /* states with a shadow */
    int by_later, by_earlier; /* dark sections whose first blocker lies beyond / before them */
    int disagree;         /* sections the independent caster classifies otherwise */
    int checked;          /* fully dark or fully lit sections checked */
} oblique_ctx;

/* Independent ray caster on a fine polyline of the rod's own shape (SUB points per
 * element): from the face point of section i (its centre line point, h/2 toward the lit
 * face), along u; the blocking crossing nearest to the face point whose arc length
 * differs from the section's by more than `excl`.  Returns its S, or -1 if none. */
static double first_blocker(const lce_split *s, int i, double excl)
{
    static double X[SUB * 512 + 1], Y[SUB * 512 + 1], SS[SUB * 512 + 1];
    const int n = s->n_s, m = SUB * n;
    for (int e = 0; e < n; e++)
        for (int k = 0; k < SUB; k++) {
            double th;
            lce_rod_shape_at(s->rod, e, (double)k / SUB, &X[SUB * e + k], &Y[SUB * e + k], &th);
            SS[SUB * e + k] = s->S[e] + (double)k / SUB * (s->S[e + 1] - s->S[e]);
        }
    X[m] = s->rod->x[n]; Y[m] = s->rod->y[n]; SS[m] = s->S[n];
    const double a = s->p->alpha, ux = sin(a), uy = cos(a);
    int e = i;   /* quad_s = 1: section i is element i's midpoint */
    double x, y, th;
    lce_rod_shape_at(s->rod, e, 0.5, &x, &y, &th);
    double f = cos(th + a) >= 0.0 ? 0.5 * s->p->h : -0.5 * s->p->h;
    double fx = x - f * sin(th), fy = y + f * cos(th), Si = s->S_cs[i];
    double best_t = INFINITY, best_S = -1.0;
    for (int j = 0; j < m; j++) {
        if (fabs(0.5 * (SS[j] + SS[j + 1]) - Si) < excl) continue;
        /* F + t u = P_j + r (P_j+1 - P_j), t > 0, 0 <= r <= 1 */
        double dx = X[j + 1] - X[j], dy = Y[j + 1] - Y[j];
        double det = dx * uy - dy * ux;
        if (det == 0.0) continue;
        double px = X[j] - fx, py = Y[j] - fy;
        double t = (dx * py - dy * px) / det, r = (ux * py - uy * px) / det;
        if (t > 0.0 && r >= 0.0 && r <= 1.0 && t < best_t) {
            best_t = t;
            best_S = SS[j] + r * (SS[j + 1] - SS[j]);
        }
    }
    return best_S;
}

static void oblique_probe(const lce_split *s, void *vctx)
{
    oblique_ctx *c = vctx;
    const double *lit = lce_split_shade_start(s);   /* the accepted shape's lit * frac */
    int any = 0;
    for (int i = 0; i < s->n_cs; i++) {
        double frac = lit[i] / s->lit[i], he = s->S[i + 1] - s->S[i];
        if (frac < 1.0) any = 1;
        if (frac > 0.0 && frac < 1.0) continue;     /* an edge runs through this share */
        c->checked++;
        if (frac == 0.0) {   /* dark: blocked by a part farther than one element */
            double Sb = first_blocker(s, i, he);
            if (Sb < 0.0) c->disagree++;
            else if (Sb > s->S_cs[i]) c->by_later++;
            else c->by_earlier++;
        } else if (first_blocker(s, i, 2.0 * he) >= 0.0) {   /* lit: nothing beyond two */
            c->disagree++;
        }
    }
    c->shaded_states += any;
}

START_TEST(oblique_light_later_part_shades_earlier_part)
{
    /* C_ch = 3e-2 under light 0.5 rad off the vertical, from the upper left (the beam
     * curls back over its base) and from the upper right (its steep end stands in the
     * light's way).  Every section wholly dark or wholly lit in the coupled run is
     * checked against an independent ray caster on a 16x finer polyline of the rod's
     * own shape: dark ones must be blocked, lit ones not; and the blocker of the dark
     * ones is a later part of the beam (measured: always). */
    const char *alphas[] = {"alpha=-0.5", "alpha=0.5"};
    for (int k = 0; k < 2; k++) {
        lce_params p;
        load(&p, "bend");
        const char *kv[] = {"C_ch=3e-2", "quad_s=1", "n_s=16", "n_z=8", "adapt=off", "dt=0.1", "shadow=on"};
        for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++) set(&p, kv[i]);
        set(&p, alphas[k]);
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        oblique_ctx c = {0, 0, 0, 0, 0};
        ck_assert_int_eq(run_to(s, 30.0, oblique_probe, &c), LCE_OK);
        lce_split_stats st;
        lce_split_get_stats(s, &st);
        fprintf(stderr, "oblique %s: %d of %ld states shaded (largest shaded share of the lit length %.3f); "
                "%d whole sections checked against the independent caster, %d disagree; dark sections "
                "shaded by a later part %d, by an earlier part %d; split iterations per step %.3f (max %d)\n",
                alphas[k], c.shaded_states, st.steps, st.shaded_max, c.checked, c.disagree, c.by_later,
                c.by_earlier, (double)st.split_iters / st.steps, st.split_iters_max);
        ck_assert_int_gt(c.shaded_states, 10);
        ck_assert_int_eq(c.disagree, 0);
        ck_assert_int_gt(c.by_later, 0);
        ck_assert_int_eq(c.by_earlier, 0);
        ck_assert_int_eq(st.rejected_steps, 0);
        lce_split_free(s);
    }
}
END_TEST

START_TEST(no_allocation_in_the_shaded_time_loop)
{
    lce_params p;
    load(&p, "bend");
    const char *kv[] = {"C_ch=3e-2", "quad_s=1", "n_s=16", "n_z=8", "adapt=off", "dt=0.1", "shadow=on"};
    for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++) set(&p, kv[i]);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(run_to(s, 3.0, NULL, NULL), LCE_OK);   /* shaded from 1.3 s on */
    lce_split_stats st0, st1;
    lce_split_get_stats(s, &st0);
    struct mallinfo2 m0 = mallinfo2();
    ck_assert_int_eq(run_to(s, 7.8, NULL, NULL), LCE_OK);
    struct mallinfo2 m1 = mallinfo2();
    lce_split_get_stats(s, &st1);
    fprintf(stderr, "shaded time loop: %ld steps, %ld shaded, heap in use change %ld bytes\n",
            st1.steps - st0.steps, st1.shaded_steps - st0.shaded_steps, (long)m1.uordblks - (long)m0.uordblks);
    ck_assert_int_gt(2 * (st1.shaded_steps - st0.shaded_steps), st1.steps - st0.steps);
    ck_assert(m1.uordblks == m0.uordblks && m1.hblkhd == m0.hblkhd);
    lce_split_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("shade");
    TCase *g = tcase_create("geometry");
    tcase_add_test(g, straight_beam_is_never_shaded);
    tcase_add_test(g, semicircle_from_above_shades_the_geometric_set);
    tcase_add_test(g, overhang_later_arm_shades_earlier_arm_obliquely);
    suite_add_tcase(s, g);
    TCase *c = tcase_create("coupled");
    tcase_set_timeout(c, 120);
    tcase_add_test(c, no_shadow_possible_bit_identical);
    tcase_add_test(c, curled_bend_shadow_changes_the_answer);
    tcase_add_test(c, oblique_light_later_part_shades_earlier_part);
    tcase_add_test(c, no_allocation_in_the_shaded_time_loop);
    suite_add_tcase(s, c);
    return s;
}

int main(void)
{
    return check_run(suite());
}
