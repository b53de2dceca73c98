/* test_review.c -- the code added since issue 11 against answers found independently of
 * it (issue 21 item 6: a review planted 18 bugs there, 11 passed the whole suite).  Each
 * case names the kind of bug it catches; tests/mutants.txt plants them (the review-*
 * entries and those after them), docs/accuracy.md lists which case kills which.
 *   - tol's claims and bounds: the order the rod's method shows (n_s = 8, 16 against
 *     n_s = 128) against lce_rod_default_order; the vibration budget's first frequency
 *     against the frequency equation of a cantilever with a tip mass; the turning and
 *     release bounds against the rod's own tip angle and deflection under tip loads,
 *     gravity and a tip mass; an axial tip load's stretch F L/(E A);
 *   - self-shadowing: the polyline holds every Gauss section (quad_s = 2); the light a
 *     step ends with is the shading of the shape it reaches;
 *   - outputs: the stress with Kelvin-Voigt eta against the exact solution of a
 *     clamped-clamped bar half strained; the per-cycle kinetic energy against the sup
 *     within each cycle of a hand-made series; sweep.tsv against a hand-written record;
 *   - non-default settings: the steady temperature with T_env != T_0 (a shift of T_env
 *     shifts T by as much, exactly; the full system's fixed point); generalized-alpha's
 *     local error constant against the true local error of one step of the oscillator;
 *     decay = off's bound under partial light against decay = on;
 *   - both sides of a refusal: log(a, b, n) with b <= 0, dt_min = dt accepted;
 *   - the narrow ones, with a margin: a release's free fall against -g t^2/2; the grid of
 *     stability --find (its points by hand; a crossing in the last interval found). */
#include <check.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lce_error.h"
#include "metrics.h"
#include "split.h"
#include "rod_impl.h"
#include "stability_impl.h"
#include "sweep.h"
#include "util_check.h"
#include "util_rod.h"
#include "util_scene.h"

#define PI 3.14159265358979323846

/* ---- tol's claims ------------------------------------------------------------------ */

/* The quasi-static rod (its default method for p) on a uniform mesh of n elements under
 * eb = 0 and kappa_s = k0 e^{S/L} (scaled per m): the tip (x, y). */
static void static_tip(const lce_params *p, int n, double k0, double *tip)
{
    double S[129], ks[256], eb[256] = {0};
    rod_mesh(S, n, p->L, 1.0);
    lce_rod *r = lce_rod_alloc(p, S, n, NULL);
    ck_assert_ptr_nonnull(r);
    for (int e = 0; e < n; e++)
        for (int q = 0; q < r->nq; q++) {
            const double s = S[e] + r->xi[q] * (S[e + 1] - S[e]);
            ks[r->nq * e + q] = k0 * exp(s / p->L);
        }
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
    lce_rod_accept(r);
    tip[0] = r->x[n];
    tip[1] = r->y[n];
    lce_rod_free(r);
}

START_TEST(the_order_tol_claims_is_the_order_measured)
{
    /* tol's n_s model takes the rod's order from lce_rod_default_order: 4 where the
     * order-4 closed form serves, 2 where Newton does.  Measured: the tip's error at
     * n_s = 8, 16 against n_s = 128, its observed order; each load alone. */
    const char *loads[] = {"none", "tip_force_x=2e-6", "tip_force_y=2e-6", "gravity=9.81"};
    for (int c = 0; c < 4; c++) {
        lce_params p;
        lce_params_defaults(&p);
        p.bc = LCE_BC_CLAMPED_FREE;
        p.quad_s = 2;
        if (c) set(&p, loads[c]);
        const double k0 = 100.0;   /* ~0.9 rad of turning at L = 5 mm */
        double ref[2], a[2], b[2];
        static_tip(&p, 128, k0, ref);
        static_tip(&p, 8, k0, a);
        static_tip(&p, 16, k0, b);
        const double ea = hypot(a[0] - ref[0], a[1] - ref[1]), eb = hypot(b[0] - ref[0], b[1] - ref[1]);
        const double order = log2(ea / eb);
        const int claim = lce_rod_default_order(&p);
        fprintf(stderr, "order claim, %s: tip error n_s = 8: %.3e L, 16: %.3e L, observed order %.2f, "
                "claimed %d\n", loads[c], ea / p.L, eb / p.L, order, claim);
        ck_assert_double_lt(fabs(order - claim), 0.5);
    }
}
END_TEST

/* The frequency equation of a cantilever with tip mass ratio mu = M/(rho A L):
 * 1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b) = 0, its first root. */
static double tipmass_root(double mu)
{
    double a = 0.5, b = 1.875104069 + 1e-6;
#define F(x) (1.0 + cos(x) * cosh(x) + mu * (x) * (cos(x) * sinh(x) - sin(x) * cosh(x)))
    ck_assert(F(a) * F(b) < 0.0);
    for (int i = 0; i < 200; i++) {
        double m = 0.5 * (a + b);
        if (F(a) * F(m) <= 0.0) b = m;
        else a = m;
    }
#undef F
    return 0.5 * (a + b);
}

START_TEST(the_vibration_budget_frequency_has_the_tip_mass)
{
    /* lce_split_omega1 (Rayleigh: 3 EI/(L^3 (33/140 m + M))) against the exact first
     * root: within 1.6 % for mu = 0 (Rayleigh's own error, 1.46 %) and 0.2 % for mu >= 0.5 */
    const double MU[4] = {0.0, 0.5, 1.0, 4.0};
    for (int c = 0; c < 4; c++) {
        lce_params p;
        lce_params_defaults(&p);
        p.bc = LCE_BC_CLAMPED_FREE;
        p.tip_mass = MU[c] * p.rho * lce_area(&p) * p.L;
        const double b = tipmass_root(MU[c]);
        const double w = b * b * sqrt(p.E * lce_inertia(&p) / (p.rho * lce_area(&p) * pow(p.L, 4)));
        const double w1 = lce_split_omega1(&p);
        fprintf(stderr, "first mode, tip mass mu = %.1f: exact %.6g rad/s, the budget's %.6g (%+.2e)\n", MU[c], w,
                w1, w1 / w - 1.0);
        ck_assert_double_lt(fabs(w1 / w - 1.0), MU[c] > 0.0 ? 2e-3 : 1.6e-2);
    }
}
END_TEST

/* The quasi-static rod's tip (x, y, angle) on n uniform elements under its loads (no light). */
static void loaded_tip(const lce_params *p, int n, double *tip)
{
    double S[129], z[256] = {0};
    rod_mesh(S, n, p->L, 1.0);
    lce_rod *r = lce_rod_alloc(p, S, n, NULL);
    ck_assert_ptr_nonnull(r);
    ck_assert_int_eq(lce_rod_step(r, 0.0, z, z), LCE_OK);
    lce_rod_accept(r);
    tip[0] = r->x[n];
    tip[1] = r->y[n];
    tip[2] = r->theta[n];
    lce_rod_free(r);
}

START_TEST(an_axial_tip_load_stretches_by_FL_over_EA)
{
    /* a straight cantilever under an axial tip load F (tension and compression below
     * buckling) carries N = F everywhere: the tip at L (1 + F/(E A)) exactly (eq. 8's
     * extensible rod) */
    const double F[2] = {2e-4, -2e-4};
    for (int c = 0; c < 2; c++) {
        lce_params p;
        lce_params_defaults(&p);
        p.bc = LCE_BC_CLAMPED_FREE;
        p.J = 0.0;
        p.tip_angle0 = 0.0;
        p.tip_force_x = F[c];
        double tip[3];
        loaded_tip(&p, 8, tip);
        const double want = p.L * (1.0 + F[c] / (p.E * lce_area(&p)));
        fprintf(stderr, "axial tip load %+.0e N: tip x - L %.6e m, F L/(E A) %.6e m, tip y %.1e m\n", F[c],
                tip[0] - p.L, want - p.L, tip[1]);
        ck_assert_double_lt(fabs(tip[0] - want), 1e-9 * fabs(want - p.L));
        ck_assert_double_lt(fabs(tip[1]), 1e-12 * p.L);
    }
}
END_TEST

START_TEST(the_a_priori_bounds_hold_the_loads)
{
    /* tol's turning bound (lce_split_turning: the linear elastica's tip angle, q L^3/(6 EI)
     * + (m_tip g + F) L^2/(2 EI)) must hold the rod's own tip angle under each load, and
     * be near it where the loads are small; the vibration budget's release amplitude
     * (rho A g L^4/(8 EI) + m_tip g L^3/(3 EI) + F L^3/(3 EI), in L) is the static tip
     * deflection, within 1 % at a deflection of ~0.05 L (the elastica's shortening).
     * The rod on 64 elements (Newton, 2nd order: its own error ~1e-4 here). */
    const char *loads[4][3] = {{"tip_force_y=-2e-7", NULL, NULL},
                               {"tip_force_x=1e-7", "tip_force_y=-2e-7", NULL},
                               {"gravity=1", NULL, NULL},
                               {"gravity=1", "tip_mass=6e-8", NULL}};
    for (int c = 0; c < 4; c++) {
        lce_params p;
        lce_params_defaults(&p);
        p.bc = LCE_BC_CLAMPED_FREE;
        p.J = 0.0;
        p.tip_angle0 = 0.0;
        p.quad_s = 1;
        for (int k = 0; k < 3 && loads[c][k]; k++) set(&p, loads[c][k]);
        double tip[3];
        loaded_tip(&p, 64, tip);
        const double th = lce_split_turning(&p), amp = lce_split_vib_amplitude(&p);
        const double defl = hypot(tip[0] - p.L, tip[1]) / p.L;
        fprintf(stderr, "a-priori bounds, %s %s: tip angle %.5f rad, the turning bound %.5f (%.3f); deflection "
                "%.5f L, the release amplitude %.5f L (%+.2e)\n", loads[c][0], loads[c][1] ? loads[c][1] : "",
                fabs(tip[2]), th, th / fabs(tip[2]), defl, amp, amp / defl - 1.0);
        ck_assert_double_ge(th, fabs(tip[2]));
        if (c == 1) continue;   /* the axial part counted whole (hypot): a bound, not near */
        ck_assert_double_le(th, 1.05 * fabs(tip[2]));
        ck_assert_double_lt(fabs(amp / defl - 1.0), 1e-2);
    }
}
END_TEST

/* ---- self-shadowing with two sections per element ----------------------------------- */

START_TEST(the_shadow_polyline_holds_every_section)
{
    /* split_shade.c: the polyline through the nodes, the element midpoints and every
     * cross-section (the rod's own shape there).  bend ships quad_s = 2: 4 vertices an
     * element, the section points among them bit for bit. */
    lce_params p;
    load(&p, "bend");
    set(&p, "shadow=on");
    set(&p, "C_ch=3e-2");
    set(&p, "tol=0");
    ck_assert_int_eq(p.quad_s, 2);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(run_to(s, 4.0, NULL, NULL), LCE_OK);   /* curled: every vertex apart */
    static lce_state st;
    lce_state_init(&st);
    lce_split_state(s, &st);
    lce_state_var *vx = lce_state_find(&st, "shade.x0"), *vy = lce_state_find(&st, "shade.y0");
    ck_assert(vx && vy);
    const double *x = vx->ptr, *y = vy->ptr;
    const int n = s->n_s;
    ck_assert_int_eq((int)vx->n, 4 * n + 1);
    int missing = 0;
    for (int e = 0; e < n; e++)
        for (int q = 0; q < 2; q++) {
            double xs, ys, th;
            lce_rod_shape_at(s->rod, e, s->rod->xi[q], &xs, &ys, &th);
            int found = 0;
            for (size_t j = 0; j < vx->n; j++) found |= x[j] == xs && y[j] == ys;
            missing += !found;
        }
    fprintf(stderr, "shadow polyline, bend quad_s = 2, n_s = %d: %zu vertices, %d sections missing\n", n, vx->n,
            missing);
    ck_assert_int_eq(missing, 0);
    lce_split_free(s);
}
END_TEST

/* After an accepted step: the largest |lit0 - lit1| over the unshaded light, and whether
 * any section is shaded. */
static void consistency_check(lce_split *s, double *worst, int *shaded)
{
    static lce_state st;
    lce_state_init(&st);
    lce_split_state(s, &st);
    const lce_state_var *l0 = lce_state_find(&st, "shade.lit0"), *l1 = lce_state_find(&st, "shade.lit1");
    ck_assert(l0 && l1 && l0->n == l1->n);
    const double *a = l0->ptr, *b = l1->ptr;
    int any = 0;
    for (int i = 0; i < s->n_cs; i++) {
        if (!(s->lit[i] > 0.0)) continue;
        *worst = fmax(*worst, fabs(a[i] - b[i]) / s->lit[i]);
        any |= a[i] < s->lit[i];
    }
    *shaded += any;
}

START_TEST(the_shaded_light_is_the_light_of_the_shape_reached)
{
    /* the staggered iteration's fixed point: the light a step takes at its end (shade.lit1,
     * from the rod's last iterate) is the shading of the shape it ends at (shade.lit0,
     * recomputed at accept), to the split's tolerance -- not the shading of the first
     * guess (the shape extrapolated from the last two steps: 0.5 off) */
    lce_params p;
    load(&p, "bend");
    const char *kv[] = {"C_ch=3e-2", "quad_s=1", "n_s=16", "n_z=8", "adapt=off", "dt=0.1", "shadow=on"};
    for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++) set(&p, kv[i]);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    double worst = 0.0;
    int shaded = 0;
    for (int k = 0; k < 60; k++) {   /* steady light: fixed steps to 6 s */
        ck_assert_int_eq(lce_split_step(s, p.dt, k == 0), LCE_OK);
        lce_split_accept(s, p.dt);
        consistency_check(s, &worst, &shaded);
    }
    fprintf(stderr, "shaded light at the step's end against the shape reached: %d shaded states, largest "
            "difference %.2e of the unshaded light\n", shaded, worst);
    ck_assert_int_gt(shaded, 20);
    ck_assert_double_lt(worst, 1e-2);   /* measured 1.1e-3 (an edge moves with the last iterate) */
    lce_split_free(s);
}
END_TEST

/* ---- outputs nothing else reads ------------------------------------------------------ */

START_TEST(the_kelvin_voigt_stress_of_a_half_strained_bar)
{
    /* clamped-clamped, the left half's eps_bar ramps at rate r, the right half's stays 0:
     * the halves in series, x = lambda_L - 1 = -(lambda_R - 1) obeys 2 E x + 2 eta x' =
     * E r t, and the axial stress (N/A) is -E r t / 2 whatever eta: the viscous parts
     * -+ eta x' of the two halves balance.  Without eta's part in the force, the stress
     * would be -E x, off by eta x' = E r tau/2 (1 - e^{-t/tau}), tau = eta/E. */
    lce_params p;
    lce_params_defaults(&p);
    p.bc = LCE_BC_CLAMPED_CLAMPED;
    p.inertia = 1;
    p.gravity = 0.0;
    const double tau = 2e-3, r = 1.0;   /* eps_bar rate [1/s] */
    p.eta = tau * p.E;
    const int n = 8;
    double S[9], eb[16], ks[16] = {0};
    rod_mesh(S, n, p.L, 1.0);
    lce_rod *rod = lce_rod_alloc(&p, S, n, NULL);
    ck_assert_ptr_nonnull(rod);
    const double dt = 2e-5;
    double worst = 0.0, visc = 0.0;
    for (int k = 1; k <= 500; k++) {
        const double t = k * dt;
        for (int i = 0; i < rod->nq * n; i++) eb[i] = i < rod->nq * n / 2 ? r * t : 0.0;
        ck_assert_int_eq(lce_rod_step(rod, dt, eb, ks), LCE_OK);
        lce_rod_accept(rod);
        const double sig = rod->fx[0] / lce_area(&p), exact = -0.5 * p.E * r * t;
        if (t >= 5.0 * tau) worst = fmax(worst, fabs(sig - exact));
        visc = 0.5 * p.E * r * tau * (1.0 - exp(-t / tau));
    }
    fprintf(stderr, "Kelvin-Voigt bar (tau = %g s): stress off -E r t/2 by at most %.3e Pa after 5 tau; "
            "the viscous part %.3e Pa\n", tau, worst, visc);
    ck_assert_double_lt(worst, 1e-2 * visc);
    lce_rod_free(rod);
}
END_TEST

START_TEST(the_cycle_energy_is_the_sup_within_each_cycle)
{
    /* y = sin(2 pi t) from t = 0.25 (falls first, so the first up-crossing counted is
     * t = 1), E_kin = t: the largest E_kin sampled inside cycle [j, j+1] is below j + 1
     * and within one sample of it; K cycles give E_cycle in ((K+3)/2 - dt, (K+3)/2]. */
    enum { N = 800 };
    static double t[N], y[N], ek[N];
    const double dt = 0.013;
    for (int i = 0; i < N; i++) {
        t[i] = 0.25 + dt * i;
        y[i] = sin(2.0 * PI * t[i]);
        ek[i] = t[i];
    }
    lce_osc_opts o;
    lce_osc_defaults(&o, 1.0);
    lce_osc m;
    ck_assert_int_eq(lce_osc_analyze(&o, N, t, y, NULL, NULL, ek, &m), LCE_OK);
    const int K = m.cycles;
    const double want = 0.5 * (K + 3);
    fprintf(stderr, "per-cycle energy: %d cycles, E_cycle %.6f, the sup's mean %.6f (one sample %.3f)\n", K,
            m.E_cycle, want, dt);
    ck_assert_int_eq(K, (int)floor(t[N - 1]) - 1);
    ck_assert_double_le(m.E_cycle, want + 1e-12);
    ck_assert_double_gt(m.E_cycle, want - dt);
}
END_TEST

static char BIN[PATH_MAX], ROOT[PATH_MAX], TMP[PATH_MAX];

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs(text, f);
    fclose(f);
}

/* The cell of sweep.tsv's data row 0 under the header's column `name`. */
static void sweep_cell(const char *text, const char *name, char *out, size_t len)
{
    const char *h = text + 2, *row = strchr(text, '\n') + 1;
    int c = 0;
    for (const char *p = h; p < row;) {
        size_t l = strcspn(p, "\t\n");
        if (l == strlen(name) && !strncmp(p, name, l)) break;
        p += l + 1;
        c++;
        ck_assert_msg(p < row, "no column %s", name);
    }
    const char *p = row;
    for (int k = 0; k < c; k++) p = strchr(p, '\t') + 1;
    size_t l = strcspn(p, "\t\n");
    snprintf(out, len, "%.*s", (int)(l < len ? l : len - 1), p);
}

START_TEST(sweep_tsv_copies_each_record_field_from_its_own)
{
    /* a one-point sweep run, then its record rewritten by hand with distinct values:
     * `collect` puts each under its own column; then the point made a failed run by hand
     * (a partial summary with metrics): no metrics in its row */
    char spec[PATH_MAX + 32], dir[PATH_MAX + 32], path[PATH_MAX + 64], v[256];
    snprintf(spec, sizeof spec, "%s/t.sweep", TMP);
    snprintf(dir, sizeof dir, "%s/sw", TMP);
    write_file(spec, "scene = bend\nt_end = 0.1\ntol = 0\nJ = 200\n");
    snprintf(path, sizeof path, "%s/o.txt", TMP);
    char epath[PATH_MAX + 64];
    snprintf(epath, sizeof epath, "%s/e.txt", TMP);
    const char *args[] = {"sweep", spec, "--out", dir, "--engine", "serial", NULL};
    ck_assert_int_eq(bin_wait(bin_spawn(BIN, ROOT, args, path, epath)), 0);
    snprintf(path, sizeof path, "%s/points/0000/point.tsv", dir);
    size_t n;
    char *rec = read_all(path, &n);
    ck_assert_ptr_nonnull(rec);
    ck_assert_msg(strstr(rec, "\nwall_s\t") && strstr(rec, "\ncpu_s\t"), "%s", rec);
    /* the same record, its times and host replaced */
    char *out = malloc(n + 256), *o = out;
    for (char *line = rec; *line;) {
        char *e = strchr(line, '\n');
        size_t l = e ? (size_t)(e - line + 1) : strlen(line);
        if (!strncmp(line, "wall_s\t", 7)) o += sprintf(o, "wall_s\t12.5\n");
        else if (!strncmp(line, "cpu_s\t", 6)) o += sprintf(o, "cpu_s\t3.25\n");
        else if (!strncmp(line, "host\t", 5)) o += sprintf(o, "host\tnode-7\n");
        else { memcpy(o, line, l); o += l; }
        line += l;
    }
    *o = '\0';
    write_file(path, out);
    free(out);
    free(rec);
    snprintf(path, sizeof path, "%s/o.txt", TMP);
    const char *cargs[] = {"collect", dir, NULL};
    ck_assert_int_eq(bin_wait(bin_spawn(BIN, ROOT, cargs, path, epath)), 0);
    snprintf(path, sizeof path, "%s/sweep.tsv", dir);
    char *t = read_all(path, &n);
    ck_assert_ptr_nonnull(t);
    sweep_cell(t, "wall_s", v, sizeof v);
    ck_assert_str_eq(v, "12.5");
    sweep_cell(t, "cpu_s", v, sizeof v);
    ck_assert_str_eq(v, "3.25");
    sweep_cell(t, "host", v, sizeof v);
    ck_assert_str_eq(v, "node-7");
    sweep_cell(t, "status", v, sizeof v);
    ck_assert_str_eq(v, "complete");
    free(t);
    /* the same point as a failed run: its summary under the partial name, with metrics of
     * the unfinished window, its record failed -- sweep.tsv shows no metrics for it */
    char a[PATH_MAX + 64], b[PATH_MAX + 64];
    snprintf(a, sizeof a, "%s/points/0000/summary.tsv", dir);
    snprintf(b, sizeof b, "%s/points/0000/summary.partial.tsv", dir);
    ck_assert_int_eq(rename(a, b), 0);
    FILE *f = fopen(b, "a");
    ck_assert_ptr_nonnull(f);
    fputs("osc_state\tlimit_cycle\nosc_freq_Hz\t18.7\nosc_amp_m\t1e-3\n", f);
    fclose(f);
    snprintf(a, sizeof a, "%s/points/0000/point.tsv", dir);
    rec = read_all(a, &n);
    ck_assert_ptr_nonnull(rec);
    char *st = strstr(rec, "\nstatus\t");
    ck_assert_ptr_nonnull(st);
    char *eol = strchr(st + 1, '\n');
    char *fixed = malloc(n + 64);
    snprintf(fixed, n + 64, "%.*s\nstatus\tfailed%s", (int)(st - rec), rec, eol ? eol : "\n");
    write_file(a, fixed);
    free(fixed);
    free(rec);
    char opath[PATH_MAX + 64];
    snprintf(opath, sizeof opath, "%s/o2.txt", TMP);
    ck_assert_int_ne(bin_wait(bin_spawn(BIN, ROOT, cargs, opath, epath)), 0);
    t = read_all(path, &n);
    ck_assert_ptr_nonnull(t);
    sweep_cell(t, "status", v, sizeof v);
    ck_assert_str_eq(v, "failed");
    sweep_cell(t, "osc_state", v, sizeof v);
    ck_assert_str_eq(v, "-");
    sweep_cell(t, "osc_freq_Hz", v, sizeof v);
    ck_assert_str_eq(v, "nan");
    sweep_cell(t, "cpu_s", v, sizeof v);
    ck_assert_str_eq(v, "3.25");
    free(t);
}
END_TEST

/* ---- settings the scenes leave at their defaults ------------------------------------- */

START_TEST(the_steady_temperature_follows_T_env)
{
    /* K (T - T_env) = bw .* H (H from n_c only; a uniform T - T_0 bends nothing): raising
     * T_env by 10 K (T_0 kept) raises the steady T by 10 K everywhere and leaves the
     * angles as they are; and the linearization's full system (stability_lin.c) has its
     * fixed point there */
    double *T[2] = {NULL, NULL}, *th[2] = {NULL, NULL};
    size_t nT = 0;
    int ncs = 0;
    for (int c = 0; c < 2; c++) {
        lce_params p;
        load(&p, "oscill");
        set(&p, "decay=on");
        set(&p, "tau=1");
        set(&p, "damping=0.5");
        set(&p, "alpha=1.2");
        set(&p, "J=1000");
        set(&p, "effects=both");
        set(&p, c ? "T_env=306" : "T_env=296");
        ck_assert(p.T_0 == 296.0 && p.effects == LCE_FX_BOTH && p.h_c > 0.0);
        char err[512];
        lce_stab *st = lce_stab_alloc(&p, NULL);
        ck_assert_ptr_nonnull(st);
        ck_assert_msg(lce_stab_steady(st, NULL, err, sizeof err) == LCE_OK, "%s", err);
        ck_assert(st->use_heat);
        nT = (size_t)st->n_cs * st->n_z;
        ncs = st->n_cs;
        T[c] = malloc(nT * sizeof(double));
        th[c] = malloc((size_t)ncs * sizeof(double));
        memcpy(T[c], st->T, nT * sizeof(double));
        memcpy(th[c], lce_stab_theta(st, NULL), (size_t)ncs * sizeof(double));
        /* the steady state is the full system's fixed point: F(x) = 0 in the heat rows,
         * against what 1 K of excess temperature everywhere would leave there */
        double *x = malloc((size_t)st->nf * sizeof(double)), *F = malloc((size_t)st->nf * sizeof(double));
        lce_stab_full_state(st, x);
        ck_assert_int_eq(lce_stab_full_residual(st, x, F), LCE_OK);
        double f0 = 0.0, f1 = 0.0;
        for (size_t k = 0; k < nT; k++) f0 = fmax(f0, fabs(F[st->iT + k]));
        for (size_t k = 0; k < nT; k++) x[st->iT + k] += 1.0;
        ck_assert_int_eq(lce_stab_full_residual(st, x, F), LCE_OK);
        for (size_t k = 0; k < nT; k++) f1 = fmax(f1, fabs(F[st->iT + k]));
        fprintf(stderr, "steady state, T_env = %s K: the heat rows' residual %.2e, with 1 K more everywhere %.2e\n",
                c ? "306" : "296", f0, f1);
        ck_assert_double_lt(f0, 1e-7 * f1);   /* measured 2.7e-9 K worth */
        free(x);
        free(F);
        lce_stab_free(st);
    }
    double dT = 0.0, dth = 0.0, rise = 0.0;
    for (size_t k = 0; k < nT; k++) {
        dT = fmax(dT, fabs(T[1][k] - T[0][k] - 10.0));
        rise = fmax(rise, T[0][k] - 296.0);
    }
    for (int i = 0; i < ncs; i++) dth = fmax(dth, fabs(th[1][i] - th[0][i]));
    fprintf(stderr, "steady T, T_env 296 -> 306 K: T - 10 K moves by %.2e K (the light's rise %.3g K), the "
            "angles by %.2e rad\n", dT, rise, dth);
    ck_assert_double_gt(rise, 0.1);
    ck_assert_double_lt(dT, 1e-9);
    ck_assert_double_lt(dth, 1e-9);
    for (int c = 0; c < 2; c++) {
        free(T[c]);
        free(th[c]);
    }
}
END_TEST

START_TEST(the_ga_error_constant_is_the_local_error)
{
    /* one generalized-alpha step of x'' = -x from x = sin t at t = 0 (x = 0, v = 1), with
     * the scheme's own acceleration a_n = a(t_n + (am - af) dt) (where its sequence runs,
     * checked below over 3000 steps): the position's true local error over dt^2 (a_1 -
     * a_0) is the controller's constant (rod.h err_coef) to 1e-4 at dt = 1e-3 */
    const double RHO[4] = {1.0, 0.75, 0.5, 0.0};
    for (int c = 0; c < 4; c++) {
        rod_ga g;
        rod_ga_set(&g, RHO[c]);
        const double am = g.am, af = g.af, b = g.beta, gm = g.gamma, d = am - af, dt = 1e-3;
        double x = 0.0, v = 1.0, a = -sin(d * dt);
        double X = x + dt * v + dt * dt * (0.5 - b) * a;
        double a1 = -(am * a + (1 - af) * X + af * x) / ((1 - am) + (1 - af) * dt * dt * b);
        const double e = X + dt * dt * b * a1 - sin(dt), k = e / (dt * dt * (a1 - a));
        /* the sequence from a_0 = 0 settles on a(t + d dt) */
        a = 0.0;
        for (int i = 0; i < 3000; i++) {
            X = x + dt * v + dt * dt * (0.5 - b) * a;
            a1 = -(am * a + (1 - af) * X + af * x) / ((1 - am) + (1 - af) * dt * dt * b);
            x = X + dt * dt * b * a1;
            v += dt * ((1 - gm) * a + gm * a1);
            a = a1;
        }
        const double off = fabs(a + sin(3.0 + d * dt)), off0 = fabs(a + sin(3.0));
        fprintf(stderr, "generalized-alpha rho_inf = %.2f: local error / (dt^2 da) %.6f, err_coef %.6f; a_n after "
                "3 s off a(t + (am - af) dt) by %.1e (off a(t) by %.1e)\n", RHO[c], k, g.err, off, off0);
        ck_assert_double_lt(fabs(k / g.err - 1.0), 1e-4);
        if (RHO[c] < 1.0) ck_assert_double_lt(off, 1e-2 * off0);
    }
}
END_TEST

START_TEST(the_decay_bound_holds_under_partial_light)
{
    /* decay = off's bound on the free tip against decay = on, the light on the root half
     * only (the lever L - S, not from the lit end): bend J = 40 */
    double m = 0.0, bound = 0.0;
    table_t *H[2];
    static table_t HA, HB;
    H[0] = &HA;
    H[1] = &HB;
    lce_split *keep = NULL;
    for (int c = 0; c < 2; c++) {
        lce_params p;
        load(&p, "bend");
        set(&p, "J=40");
        set(&p, "lit_to=0.5");
        set(&p, "t_end=10");
        set(&p, c ? "decay=on" : "decay=off");
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        mk_tmp();
        ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
        read_table(tmpdir, "history", H[c]);
        rm_tmp();
        if (c == 0) keep = s;
        else lce_split_free(s);
    }
    bound = lce_split_decay_bound(keep, NULL, NULL, NULL);
    const double L = lce_split_params(keep)->L;
    lce_split_free(keep);
    ck_assert_int_eq(HA.n, HB.n);
    const int cx = table_col(&HA, "tip_x"), cy = table_col(&HA, "tip_y");
    for (int i = 0; i < HA.n; i++) m = fmax(m, hypot(HA.v[i][cx] - HB.v[i][cx], HA.v[i][cy] - HB.v[i][cy]) / L);
    fprintf(stderr, "decay = off, bend J = 40 lit on [0, 0.5 L] over 10 s: bound %.3e L, measured %.3e L (ratio %.2f)\n",
            bound, m, bound / m);
    ck_assert_double_gt(m, 1e-6);
    ck_assert_double_ge(bound, m);
    ck_assert_double_le(bound, 3.0 * m);
}
END_TEST

/* ---- both sides of a refusal ----------------------------------------------------------- */

static int spec_rc(const char *text, char *err)
{
    lce_sweep_spec *s = NULL;
    int rc = lce_sweep_spec_parse("t.sweep", text, strlen(text), &s, err, 512);
    lce_sweep_spec_free(s);
    return rc;
}

START_TEST(refusals_on_both_sides)
{
    char err[512];
    /* log(a, b, n): a > 0 and b > 0, either end */
    ck_assert_int_eq(spec_rc("scene = bend\nJ = log(1, 100, 3)\n", err), LCE_OK);
    const char *bad[] = {"scene = bend\nJ = log(0, 100, 3)\n", "scene = bend\nJ = log(1, 0, 3)\n",
                         "scene = bend\nJ = log(1, -100, 3)\n", "scene = bend\nJ = log(-1, -100, 3)\n"};
    for (int i = 0; i < 4; i++) {
        ck_assert_msg(spec_rc(bad[i], err) == LCE_EPARSE, "accepted: %s", bad[i]);
        ck_assert_msg(strstr(err, "t.sweep:2: key 'J'") && strstr(err, "needs a > 0 and b > 0"), "%s", err);
    }
    /* dt_min <= dt: equal accepted, above refused */
    lce_params p;
    load(&p, "bend");
    char e2[512];
    ck_assert_int_eq(lce_params_set(&p, "dt_min=0.05", e2, sizeof e2), LCE_OK);
    ck_assert_msg(lce_params_validate(&p, e2, sizeof e2) == LCE_OK, "dt_min = dt refused: %s", e2);
    ck_assert_int_eq(lce_params_set(&p, "dt_min=0.0500001", e2, sizeof e2), LCE_OK);
    ck_assert_int_ne(lce_params_validate(&p, e2, sizeof e2), LCE_OK);
    ck_assert_msg(strstr(e2, "dt_min must not exceed dt"), "%s", e2);
}
END_TEST

/* ---- the two caught only narrowly, now with a margin ------------------------------------- */

START_TEST(a_release_falls_freely_at_first)
{
    /* a straight, unstressed cantilever released under gravity: f_int = 0, so the tip
     * starts in free fall; the clamp's influence reaches it only after ~L^2/sqrt(EI/rho A)
     * (0.03 s here), so at t <= 40 dt = 4e-5 s the tip is at -g t^2/2 (rod_init_accel:
     * the consistent a_0 = -g for the resolved modes; it enters the steps only where
     * rho_inf < 1); measured within 4.3e-3, the discrete rod's high modes (~2.9e5 rad/s)
     * ringing about a mean 9e-5 off: bounds 1e-2 and, on the mean, 1e-3 */
    const double RHO[3] = {1.0, 0.75, 0.25};
    for (int c = 0; c < 3; c++) {
        lce_params p;
        lce_params_defaults(&p);
        p.bc = LCE_BC_CLAMPED_FREE;
        p.inertia = 1;
        p.gravity = 9.81;
        p.rho_inf = RHO[c];
        const int n = 16;
        double S[17], z[32] = {0};
        rod_mesh(S, n, p.L, 1.0);
        lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
        ck_assert_ptr_nonnull(r);
        const double dt = 1e-6;
        double worst = 0.0, mean = 0.0, kin = 0.0;
        for (int k = 1; k <= 40; k++) {
            const double vy0 = r->vy[n];
            ck_assert_int_eq(lce_rod_step(r, dt, z, z), LCE_OK);
            lce_rod_accept(r);
            /* rho_inf = 1: the reported acceleration is the step mean (rod.h), the
             * trapezoid's (v_{n+1} - v_n)/dt */
            if (c == 0) kin = fmax(kin, fabs(r->ay[n] - (r->vy[n] - vy0) / dt) / p.gravity);
            const double t = k * dt, want = -0.5 * p.gravity * t * t;
            if (k >= 4) worst = fmax(worst, fabs(r->y[n] / want - 1.0));
            if (k >= 4) mean += (r->y[n] / want - 1.0) / 37.0;
        }
        fprintf(stderr, "release under gravity, rho_inf = %.2f: tip off -g t^2/2 by at most %.2e, on average "
                "%+.2e (t = 4..40 us)\n", RHO[c], worst, mean);
        ck_assert_double_lt(worst, 1e-2);
        ck_assert_double_lt(fabs(mean), 1e-3);
        if (c == 0) {
            fprintf(stderr, "  its reported tip acceleration against (v_{n+1} - v_n)/dt: %.2e g\n", kin);
            ck_assert_double_lt(kin, 1e-9);
        }
        lce_rod_free(r);
    }
}
END_TEST

START_TEST(the_find_grid_and_a_crossing_in_its_last_interval)
{
    /* the grid by hand: linear lo + k (hi - lo)/(G - 1), log lo (hi/lo)^(k/(G-1)), both
     * ends sampled; and a crossing in the last interval [lo + 2 d, hi] found, the same
     * as from a grid that puts it in the middle */
    lce_params p;
    load(&p, "oscill");
    set(&p, "decay=on");
    set(&p, "tau=1");
    set(&p, "damping=0.5");
    set(&p, "alpha=1.2");
    set(&p, "n_s=4");
    set(&p, "n_z=2");
    char err[1024];
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    static lce_stab_find_result r;
    /* a wide range: the crossing */
    o.lo = 300.0;
    o.hi = 3000.0;
    o.points = 5;
    o.all = 1;
    ck_assert_msg(lce_stab_find(&p, &o, &r, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_int_eq(r.n_cross, 1);
    const double Jc = r.crit[0];
    int on_grid = 0;
    for (int k = 0; k < 5; k++) {
        const double want = k == 4 ? 3000.0 : 300.0 * pow(10.0, k / 4.0);
        for (int i = 0; i < r.n_path; i++) on_grid += fabs(r.path[i].key - want) <= 1e-12 * want;
    }
    ck_assert_int_eq(on_grid, 5);
    /* linear, the crossing in the last of three intervals */
    o.lo = Jc - 250.0;
    o.hi = Jc + 50.0;
    o.points = 4;
    ck_assert_msg(lce_stab_find(&p, &o, &r, err, sizeof err) == LCE_OK, "%s", err);
    on_grid = 0;
    for (int k = 0; k < 4; k++) {
        const double want = k == 3 ? o.hi : o.lo + k * (o.hi - o.lo) / 3.0;
        for (int i = 0; i < r.n_path; i++) on_grid += fabs(r.path[i].key - want) <= 1e-12 * want;
    }
    fprintf(stderr, "stability --find grid: J_c = %.6f from [300, 3000]; from [%.1f, %.1f] in 3 intervals: %d "
            "crossing(s) %.6f, %d grid points on their hand values\n", Jc, o.lo, o.hi, r.n_cross,
            r.n_cross ? r.crit[0] : NAN, on_grid);
    ck_assert_int_eq(on_grid, 4);
    ck_assert_int_eq(r.n_cross, 1);
    ck_assert_double_lt(fabs(r.crit[0] - Jc), 1e-5 * Jc);
}
END_TEST

static void setup(void) { bin_setup(BIN, ROOT, TMP, "review"); }
static void teardown(void) { bin_teardown(TMP); }

int main(void)
{
    Suite *s = suite_create("review");
    TCase *t = tcase_create("tol");
    tcase_add_test(t, the_order_tol_claims_is_the_order_measured);
    tcase_add_test(t, the_vibration_budget_frequency_has_the_tip_mass);
    tcase_add_test(t, an_axial_tip_load_stretches_by_FL_over_EA);
    tcase_add_test(t, the_a_priori_bounds_hold_the_loads);
    suite_add_tcase(s, t);
    TCase *o = tcase_create("outputs");
    tcase_set_timeout(o, 60);
    tcase_add_test(o, the_shadow_polyline_holds_every_section);
    tcase_add_test(o, the_shaded_light_is_the_light_of_the_shape_reached);
    tcase_add_test(o, the_kelvin_voigt_stress_of_a_half_strained_bar);
    tcase_add_test(o, the_cycle_energy_is_the_sup_within_each_cycle);
    suite_add_tcase(s, o);
    TCase *b = tcase_create("binary");
    tcase_set_timeout(b, 60);
    tcase_add_checked_fixture(b, setup, teardown);
    tcase_add_test(b, sweep_tsv_copies_each_record_field_from_its_own);
    suite_add_tcase(s, b);
    TCase *d = tcase_create("settings");
    tcase_set_timeout(d, 120);
    tcase_add_test(d, the_steady_temperature_follows_T_env);
    tcase_add_test(d, the_ga_error_constant_is_the_local_error);
    tcase_add_test(d, the_decay_bound_holds_under_partial_light);
    tcase_add_test(d, refusals_on_both_sides);
    tcase_add_test(d, a_release_falls_freely_at_first);
    tcase_add_test(d, the_find_grid_and_a_crossing_in_its_last_interval);
    suite_add_tcase(s, d);
    return check_run(s);
}
