/* test_dynamics.c -- Kelvin-Voigt damping and the energy ledger (rod_ec.c, rod_ga.c,
 * rod.c):
 *   - free vibration of the cantilever released from its discrete mode n decays at
 *     sigma_n = eta omega_n^2/(2E) with the damped frequency omega_n sqrt(1 - zeta_n^2),
 *     zeta_n = sigma_n/omega_n, modes 1 and 2 (continuum omega_n = (beta_n L)^2
 *     sqrt(EI/(rho A L^4)));
 *   - the ledger E(t) - E(0) = W_light - W_diss - W_num with W_num = 0 to 1e-8 of the
 *     energy scale at every step at rho_inf = 1: the three scenes, oscill with viscous
 *     damping, with Kelvin-Voigt and with both; the quasi-static remainder (the
 *     trapezoid's error of the light's work) small. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_error.h"
#include "util_check.h"
#include "util_rod.h"
#include "util_scene.h"

#define PI 3.14159265358979323846
static const double BETA_L[2] = {1.87510407, 4.69409113};   /* cantilever roots */

static double omega_exact(const lce_params *p, int k)
{
    return BETA_L[k] * BETA_L[k] * sqrt(p->E * lce_inertia(p) / (p->rho * lce_area(p) * pow(p->L, 4)));
}

/* Release from amp times discrete mode k (util_rod), steps of T_k/spp for `periods` of
 * mode k, in the dark; tip y (axial: x - L) at every step into y[0..steps]. */
static long release_mode(const lce_params *p, const double *S, int n, const double *sh, double amp,
                         double wk, int spp, double periods, int axial, double *y)
{
    const double dt = 2 * PI / wk / spp;
    const long steps = (long)(periods * spp);
    double *z = calloc((size_t)n, sizeof *z);
    lce_rod *r = lce_rod_alloc(p, S, n, NULL);
    ck_assert(z && r);
    rod_set_mode(r, sh, amp);
    y[0] = axial ? r->x[n] - p->L : r->y[n];
    for (long k = 1; k <= steps; k++) {
        ck_assert_int_eq(lce_rod_step(r, dt, z, z), LCE_OK);
        lce_rod_accept(r);
        y[k] = axial ? r->x[n] - p->L : r->y[n];
    }
    lce_rod_free(r);
    free(z);
    return steps + 1;
}

START_TEST(test_kv_decay_modes)
{
    /* Kelvin-Voigt is stiffness-proportional (C = (eta/E) K for both the axial and the
     * bending part), so every mode of the linearized rod decays on its own, at
     * eta omega_n^2/(2E).  eta gives zeta_1 = 0.02 (zeta_2 = 0.125).  n_s = 80 uniform
     * (the discrete omega_2 is 3.8e-4 above the continuum's; 1.5e-3 at n_s = 40, 2.3e-3
     * on the graded n_s = 40), 200 steps per period of the mode (trapezoid's decay and
     * phase error ~ (w dt)^2/12 = 8e-5), amplitude 1e-4 L (nonlinear terms ~1e-8).
     * Against the discrete mode's own omega_h (sigma_h = eta omega_h^2/(2E)) the
     * remaining error is the time step's alone. */
    lce_params p;
    lce_params_defaults(&p);
    p.bc = LCE_BC_CLAMPED_FREE;
    p.inertia = 1;
    const int n = 80, N = 5 * n + 3;
    double S[81], om[2];
    double *sh = malloc(sizeof(double) * 2 * N), *y = malloc(sizeof(double) * 4001);
    ck_assert(sh && y);
    rod_mesh(S, n, p.L, 1.0);
    rod_modes(&p, S, n, 2, 0, om, sh);
    p.eta = 2.0 * p.E * 0.02 / omega_exact(&p, 0);
    const double periods[2] = {8.0, 4.0};
    for (int k = 0; k < 2; k++) {
        const double w = omega_exact(&p, k), sig = p.eta * w * w / (2 * p.E);
        const double wd = w * sqrt(1 - pow(sig / w, 2));
        const double sig_h = p.eta * om[k] * om[k] / (2 * p.E), wd_h = om[k] * sqrt(1 - pow(sig_h / om[k], 2));
        long m = release_mode(&p, S, n, sh + (size_t)k * N, 1e-4, om[k], 200, periods[k], 0, y);
        double s_fit = 0, w_fit = 0;
        int np = fit_decay(y, m, 2 * PI / om[k] / 200, 0.0, &s_fit, &w_fit);
        const double es = s_fit / sig - 1, ew = w_fit / wd - 1;
        fprintf(stderr, "Kelvin-Voigt mode %d: sigma %.6g 1/s (exact eta w^2/2E %.6g: %.2e; discrete "
                "mode %.2e), damped omega %.6g (exact %.6g: %.2e; discrete %.2e), zeta %.4f, %d extrema\n",
                k + 1, s_fit, sig, es, s_fit / sig_h - 1, w_fit, wd, ew, w_fit / wd_h - 1, sig / w, np);
        ck_assert_int_ge(np, 2 * (int)periods[k] - 1);
        ck_assert_double_le(fabs(es), 1e-2);
        ck_assert_double_le(fabs(ew), 1e-3);
        ck_assert_double_le(fabs(s_fit / sig_h - 1), 1e-3);   /* the discrete mode: tighter */
        ck_assert_double_le(fabs(w_fit / wd_h - 1), 2e-4);
    }
    free(sh);
    free(y);
}
END_TEST

START_TEST(test_kv_decay_axial)
{
    /* The axial part, eta A deps/dt: the first axial mode of the cantilever (continuum
     * omega = (pi/2) sqrt(E/rho)/L, ~1200 x the first bending one) decays at
     * eta omega^2/(2E); eta for zeta = 0.02; 200 steps per axial period, amplitude
     * 1e-7 L. */
    lce_params p;
    lce_params_defaults(&p);
    p.bc = LCE_BC_CLAMPED_FREE;
    p.inertia = 1;
    const int n = 80, N = 5 * n + 3;
    double S[81], om[1];
    double *sh = malloc(sizeof(double) * N), *y = malloc(sizeof(double) * 1601);
    ck_assert(sh && y);
    rod_mesh(S, n, p.L, 1.0);
    rod_modes(&p, S, n, 1, 1, om, sh);
    const double w = 0.5 * PI * sqrt(p.E / p.rho) / p.L;
    p.eta = 2.0 * p.E * 0.02 / w;
    const double sig = p.eta * w * w / (2 * p.E), sig_h = p.eta * om[0] * om[0] / (2 * p.E);
    long m = release_mode(&p, S, n, sh, 1e-7, om[0], 200, 8.0, 1, y);
    double s_fit = 0, w_fit = 0;
    int np = fit_decay(y, m, 2 * PI / om[0] / 200, 0.0, &s_fit, &w_fit);
    const double wd_h = om[0] * sqrt(1 - pow(sig_h / om[0], 2));
    fprintf(stderr, "Kelvin-Voigt axial mode 1: omega_h/omega - 1 = %.2e; sigma %.6g 1/s (exact %.6g: "
            "%.2e; discrete mode %.2e), damped omega vs discrete %.2e, %d extrema\n", om[0] / w - 1,
            s_fit, sig, s_fit / sig - 1, s_fit / sig_h - 1, w_fit / wd_h - 1, np);
    ck_assert_int_ge(np, 15);
    ck_assert_double_le(fabs(s_fit / sig - 1), 1e-2);
    ck_assert_double_le(fabs(s_fit / sig_h - 1), 1e-3);
    ck_assert_double_le(fabs(w_fit / wd_h - 1), 2e-4);
    free(sh);
    free(y);
}
END_TEST

START_TEST(test_jacobian_fd_terms)
{
    /* The step's analytic Jacobian with every new term in force (Kelvin-Voigt, viscous
     * damping, generalized-alpha at rho_inf = 0.8 and 0 with its geometric term, tip
     * mass, tip force, gravity) against central differences, off the solution (random
     * perturbation, large forces), after a few accepted steps (nonzero a_n, strain
     * rates); quasi-static with the tip force too. */
    const int n = 24, N = 5 * n + 3;
    double S[25], eb[24], ks[24];
    double *u = malloc(sizeof(double) * N);
    ck_assert_ptr_nonnull(u);
    static const double RHO[3] = {1.0, 0.8, 0.0};
    for (int c = 0; c < 4; c++) {
        lce_params p;
        lce_params_defaults(&p);
        p.bc = LCE_BC_CLAMPED_FREE;
        p.inertia = c < 3;
        p.rho_inf = c < 3 ? RHO[c] : 1.0;
        p.eta = 3e4;
        p.damping = 3.0;
        p.gravity = 9.81;
        p.tip_mass = 0.3 * p.rho * lce_area(&p) * p.L;
        p.tip_force_x = -0.2 * p.E * lce_inertia(&p) / (p.L * p.L);
        p.tip_force_y = 0.7 * p.E * lce_inertia(&p) / (p.L * p.L);
        p.tip_angle0 = 0.7;
        rod_mesh(S, n, p.L, 5.0);
        lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
        ck_assert_ptr_nonnull(r);
        for (int e = 0; e < n; e++) {
            eb[e] = -0.01 * sin(e);
            ks[e] = (1.0 + 0.5 * cos(0.3 * e)) / p.L;
        }
        const double dt = p.inertia ? 2 * PI / omega_exact(&p, 0) / 50 : 0.0;
        for (int k = 0; k < 3; k++) {
            ck_assert_int_eq(lce_rod_step(r, dt, eb, ks), LCE_OK);
            lce_rod_accept(r);
        }
        lce_rod_get_unknowns(r, u);
        srand(7);
        for (int i = 0; i < N; i++) u[i] += (i % 5 < 3 ? 0.05 : 300.0) * ((double)rand() / RAND_MAX - 0.5);
        const double w = jac_check(r, dt, eb, ks, u);
        fprintf(stderr, "jacobian vs FD (%s, rho_inf %g, eta, damping, gravity, tip mass and force): "
                "max column rel. error %.2e\n", p.inertia ? r->method : "quasi-static", p.rho_inf, w);
        ck_assert_double_le(w, 1e-6);
        lce_rod_free(r);
    }
    free(u);
}
END_TEST

/* ---- the ledger ---------------------------------------------------------------------- */

typedef struct {
    double E0, scale, worst, worst_t, num_max;
    int dyn;
} ledger_ctx;

static double energy(const lce_rod *r) { return r->E_kin + r->E_el + r->E_grav; }

static void ledger_probe(const lce_split *s, void *vc)
{
    ledger_ctx *c = vc;
    const lce_rod *r = s->rod;
    const double dE = energy(r) - c->E0;
    c->scale = fmax(c->scale, fmax(fabs(energy(r)), fmax(fabs(r->W_light), fabs(r->W_diss))));
    const double rem = fabs(dE - (r->W_light - r->W_diss - r->W_num));
    ck_assert_msg(rem <= 1e-12 * c->scale + 1e-30, "t = %g: ledger identity off by %g", s->t, rem);
    if (fabs(r->W_num) > c->worst) {
        c->worst = fabs(r->W_num);
        c->worst_t = s->t;
    }
    if (!c->dyn) ck_assert_double_eq(r->W_diss, 0.0);
}

/* Run SCENE (with the NULL-terminated --set list kv) to t_end in-process; returns
 * max |W_num| / scale. */
static double ledger_run(const char *scene, double t_end, const char *const *kv, double *wl, double *wd,
                         double *wn)
{
    lce_params p;
    load(&p, scene);
    for (int k = 0; kv && kv[k]; k++) set(&p, kv[k]);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ledger_ctx c = {energy(s->rod), fabs(energy(s->rod)), 0, 0, 0, p.inertia};
    ck_assert_double_eq(s->rod->W_light, 0.0);
    /* the start's ledger is E - (E / Es) Es: zero up to its rounding (one of the cases on
     * oscill's 20 elements 1.3e-16 of E; exactly 0 on 16) */
    fprintf(stderr, "ledger %s: W_num at the start %.2e of the energy scale\n", scene,
            c.scale > 0 ? fabs(s->rod->W_num) / c.scale : fabs(s->rod->W_num));
    ck_assert_double_le(fabs(s->rod->W_num), 1e-15 * c.scale);
    ck_assert_int_eq(run_to(s, t_end, ledger_probe, &c), LCE_OK);
    *wl = s->rod->W_light;
    *wd = s->rod->W_diss;
    *wn = s->rod->W_num;
    fprintf(stderr, "ledger %s", scene);
    for (int k = 0; kv && kv[k]; k++) fprintf(stderr, " %s", kv[k]);
    fprintf(stderr, " (t_end %g s): W_light %.4e J, W_diss %.4e J, E %.4e J, max |W_num| %.2e of "
            "the energy scale %.3e J (at t = %g s)\n", t_end, *wl, *wd, energy(s->rod), c.worst / c.scale,
            c.scale, c.worst_t);
    lce_split_free(s);
    return c.worst / c.scale;
}

START_TEST(test_ledger_dynamic)
{
    /* rho_inf = 1: the step's energy balance is exact (rod_ga.c), so W_num stays at the
     * Newton tolerance; the light's work is positive (it drives the oscillation), the
     * dissipation positive and each term from its own expression. */
    static const char *const v0[] = {"rho_inf=1", NULL}, *const v1[] = {"rho_inf=1", "damping=3", NULL},
                             *const v2[] = {"rho_inf=1", "eta=2e4", NULL},
                             *const v3[] = {"rho_inf=1", "damping=3", "eta=2e4", NULL},
                             *const v4[] = {"rho_inf=1", "gravity=9.81", "damping=1", NULL},
                             *const v5[] = {"rho_inf=1", "tip_mass=1e-7", "tip_force_y=-2e-5", "tip_force_x=1e-5",
                                            "gravity=9.81", "eta=1e4", NULL};
    const char *const *vs[] = {v0, v1, v2, v3, v4, v5};
    double wl, wd, wn;
    for (int k = 0; k < 6; k++) {
        double w = ledger_run("oscill", k ? 0.5 : 2.0, vs[k], &wl, &wd, &wn);
        ck_assert_double_le(w, 1e-8);
        ck_assert_double_gt(wl, 0.0);
        if (k) ck_assert_double_gt(wd, 0.0);
        else ck_assert_double_eq(wd, 0.0);
    }
}
END_TEST

START_TEST(test_ledger_galpha)
{
    /* rho_inf < 1 (the oscill scene's 0.75, and 0.5 with damping and eta): the identity
     * holds at every step (ledger_probe) and the numerical dissipation W_num is positive:
     * mostly the energy of the release's unresolved modes (in the dark ~18 % of the arc's,
     * test_split), which the light's work soon dwarfs -- 6.8e-4 of the energy after 2 s of
     * growth at 0.75, 5.7e-3 after 0.5 s at 0.5. */
    static const char *const v0[] = {NULL}, *const v1[] = {"rho_inf=0.5", "damping=3", "eta=2e4", NULL};
    double wl, wd, wn;
    for (int k = 0; k < 2; k++) {
        lce_params p;
        load(&p, "oscill");
        ck_assert_double_lt(p.rho_inf, 1.0);
        const double w = ledger_run("oscill", k ? 0.5 : 2.0, k ? v1 : v0, &wl, &wd, &wn);
        ck_assert_double_le(w, k ? 1e-2 : 1.5e-3);
        ck_assert_double_gt(wn, 0.0);
        ck_assert_double_gt(wl, 0.0);
    }
}
END_TEST

START_TEST(test_ledger_quasi_static)
{
    /* Quasi-static: no kinetic energy, no dissipation; W_light by the trapezoid of the
     * elastic forces at the two equilibria of a step, W_num its error along the path
     * (O(dt^2)).  bend: the closed form has f = 0, M = 0 -- all zero to round-off. */
    static const char *const v1[] = {"dt=0.025", NULL};
    double wl, wd, wn;
    double w_ps = ledger_run("photostress", 150.0, NULL, &wl, &wd, &wn);
    ck_assert_double_gt(wl, 0.0);
    double w_half = ledger_run("photostress", 150.0, v1, &wl, &wd, &wn);
    fprintf(stderr, "photostress W_num: dt 0.05 -> 0.025: %.2e -> %.2e (order %.2f)\n", w_ps, w_half,
            log2(w_ps / w_half));
    ck_assert_double_le(w_ps, 1e-3);
    lce_params p;
    load(&p, "bend");
    const double EI_L = p.E * lce_inertia(&p) / p.L;   /* the rod's energy unit */
    double w_b = ledger_run("bend", 30.0, NULL, &wl, &wd, &wn);
    fprintf(stderr, "bend: |W_light| %.2e EI/L, max |W_num| %.2e of its own scale\n", fabs(wl) / EI_L, w_b);
    ck_assert_double_le(fabs(wl), 1e-14 * EI_L);
}
END_TEST

static Suite *dyn_suite(void)
{
    Suite *s = suite_create("dynamics");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_kv_decay_modes);
    tcase_add_test(tc, test_kv_decay_axial);
    tcase_add_test(tc, test_jacobian_fd_terms);
    tcase_add_test(tc, test_ledger_dynamic);
    tcase_add_test(tc, test_ledger_galpha);
    tcase_add_test(tc, test_ledger_quasi_static);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(dyn_suite());
}
