/* test_rod.c -- the rod stage (rod.c) against problems with known answers:
 * exact arcs, clamped-clamped stress, Jacobian vs finite differences, Newton's
 * quadratic convergence, closed-form path vs Newton, energy of the initial arc,
 * cantilever frequency, energy conservation, order in dt (smooth first-mode forcing),
 * steps far above the axial period, gravity, failure codes.  Every test that depends
 * on the mesh runs on a uniform and on a graded mesh (ratio 10, finer at the clamp). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lce_error.h"
#include "params.h"
#include "rod.h"
#include "util_check.h"
#include "util_rod.h"

#define NS 40
#define GRADE 10.0
#define PI 3.14159265358979323846

/* Geometric mesh on [0, L]: last/first element size = grade. */
static void make_mesh(double *S, int n, double L, double grade)
{
    double q = n > 1 ? pow(grade, 1.0 / (n - 1)) : 1.0, h = 1.0, sum = 0.0;
    S[0] = 0.0;
    for (int e = 0; e < n; e++) { sum += h; S[e + 1] = sum; h *= q; }
    for (int i = 0; i <= n; i++) S[i] *= L / sum;
    S[n] = L;
}

static void base_params(lce_params *p, lce_bc bc, int inertia)
{
    lce_params_defaults(p);
    p->bc = bc;
    p->inertia = inertia;
}

static double omega1(const lce_params *p)  /* first cantilever bending frequency [rad/s] */
{
    double A = lce_area(p), I = lce_inertia(p);
    return 1.8751 * 1.8751 * sqrt(p->E * I / (p->rho * A * pow(p->L, 4)));
}

static void fill(double *v, int n, double x) { for (int i = 0; i < n; i++) v[i] = x; }

/* ---- exact arc ---------------------------------------------------------------------- */

START_TEST(test_arc_exact)
{
    /* Quasi-static clamped-free, uniform kappa_s = k0: f = 0 solves the equations and
     * the chord rule integrates (6) exactly for piecewise-constant curvature, so the
     * tip is the exact arc times (1 + eps_bar) to round-off on any mesh: bound 1e-9 L.
     * Each case starts straight (k0 L = 2 pi closes the beam into a ring). */
    const double kl[] = {0.1, 1.0, 3.14159265358979, 5.0, 2 * PI};
    const double ebv[] = {0.0, -0.02};
    double S[NS + 1], eb[NS], ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    double worst = 0.0;
    for (int g = 0; g < 2; g++) {
        make_mesh(S, NS, p.L, g ? GRADE : 1.0);
        for (size_t c = 0; c < sizeof kl / sizeof *kl; c++) {
            for (int b = 0; b < 2; b++) {
                lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
                ck_assert_ptr_nonnull(r);
                double k0 = kl[c] / p.L;
                fill(ks, NS, k0);
                fill(eb, NS, ebv[b]);
                int rc = lce_rod_step(r, 0.0, eb, ks);
                ck_assert_int_eq(rc, LCE_OK);
                double lam = 1 + ebv[b];
                double tx = lam * sin(k0 * p.L) / k0, ty = lam * (1 - cos(k0 * p.L)) / k0;
                double err = hypot(r->x[NS] - tx, r->y[NS] - ty) / p.L;
                if (err > worst) worst = err;
                ck_assert_msg(err <= 1e-9, "k0L=%g eb=%g grade=%d: tip error %.3e L", kl[c],
                              ebv[b], g, err);
                ck_assert_double_le(fabs(r->theta[NS] - kl[c]), 1e-9);
                ck_assert_double_le(fabs(r->stretch[NS / 2] - lam), 1e-12);
                /* between the nodes (shape output): on the same arc */
                for (int e = 0; e < NS; e += 7)
                    for (int q = 0; q <= 4; q++) {
                        double x, y, th, sS = S[e] + 0.25 * q * (S[e + 1] - S[e]);
                        lce_rod_shape_at(r, e, 0.25 * q, &x, &y, &th);
                        double ex = lam * sin(k0 * sS) / k0, ey = lam * (1 - cos(k0 * sS)) / k0;
                        ck_assert_double_le(hypot(x - ex, y - ey) / p.L, 1e-9);
                        ck_assert_double_le(fabs(th - k0 * sS), 1e-9);
                    }
                ck_assert_double_le(r->E_el, 1e-12 * p.E * lce_inertia(&p) / p.L);
                lce_rod_accept(r);
                lce_rod_free(r);
            }
        }
    }
    printf("arc: worst tip error %.2e L over k0L in [0.1, 2pi], uniform+graded\n", worst);
}
END_TEST

/* ---- closed form (f = 0) against Newton ---------------------------------------------- */

START_TEST(test_exact_vs_newton)
{
    /* Quasi-static clamped-free without gravity uses the closed form (rod.c: f = 0 by
     * statics).  The Newton path on the same equations must give the same state to
     * round-off: random inputs, graded and uniform meshes, several accepted steps. */
    double S[NS + 1], eb[NS], ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    const double EI = p.E * lce_inertia(&p);
    double worst = 0.0, fworst = 0.0;
    srand(11);
    for (int g = 0; g < 2; g++) {
        make_mesh(S, NS, p.L, g ? GRADE : 1.0);
        lce_rod *a = lce_rod_alloc(&p, S, NS, NULL), *b = lce_rod_alloc(&p, S, NS, NULL);
        ck_assert(a && b);
        ck_assert_str_eq(a->method, "quasi-static-exact-f0");
        ck_assert_int_eq(a->order_S, 2);
        ck_assert_int_eq(lce_rod_set_method(b, LCE_ROD_STATIC), LCE_OK);
        ck_assert_int_eq(lce_rod_set_method(b, LCE_ROD_NEWMARK), LCE_EARG);
        for (int k = 0; k < 6; k++) {
            double k0 = 4.0 * ((double)rand() / RAND_MAX - 0.5);
            for (int e = 0; e < NS; e++) {
                ks[e] = (k0 + 1.5 * ((double)rand() / RAND_MAX - 0.5)) / p.L;
                eb[e] = -0.02 * (double)rand() / RAND_MAX;
            }
            ck_assert_int_eq(lce_rod_step(a, 0.0, eb, ks), LCE_OK);
            ck_assert_int_eq(lce_rod_step(b, 0.0, eb, ks), LCE_OK);
            for (int i = 0; i <= NS; i++) {
                double d = fmax(hypot(a->x[i] - b->x[i], a->y[i] - b->y[i]) / p.L,
                                fabs(a->theta[i] - b->theta[i]));
                if (d > worst) worst = d;
            }
            for (int e = 0; e < NS; e++) {
                double f = fmax(hypot(b->fx[e], b->fy[e]) * p.L * p.L / EI,
                                fabs(a->M[e] - b->M[e]) * p.L / EI);
                if (f > fworst) fworst = f;
                ck_assert_double_le(fabs(a->stretch[e] - b->stretch[e]), 1e-13);
            }
            ck_assert_double_le(fabs(a->E_el - b->E_el), 1e-13 * EI / p.L);
            lce_rod_accept(a);
            lce_rod_accept(b);
        }
        ck_assert_int_eq(a->n_factor, 0);
        ck_assert_int_gt(b->n_factor, 0);
        lce_rod_free(a);
        lce_rod_free(b);
    }
    printf("closed form vs Newton: max |dr|/L, |dtheta| %.2e; Newton |f| L^2/EI, |dM| L/EI "
           "%.2e\n", worst, fworst);
    ck_assert_double_le(worst, 1e-13);
    ck_assert_double_le(fworst, 1e-9);
}
END_TEST

/* ---- closed form of 4th order (quad_s = 2) ------------------------------------------- */

/* manufactured spontaneous strains along S (s = S/L): smooth, non-polynomial */
static double mk_kap(double s, double L) { return (1.2 + 0.8 * sin(2 * PI * s)) / L; }
static double mk_eps(double s) { return -0.01 * (1.0 + s) * (1.0 + s); }
static double mk_theta(double s) { return 1.2 * s + 0.8 * (1.0 - cos(2 * PI * s)) / (2 * PI); }

START_TEST(test_exact_cf4_order)
{
    /* With f = 0: theta' = kappa_s, r' = (1 + eps_bar) t(theta) (eqs. 6-7).  Inputs at the
     * two Gauss sections of each element; the exact tip is integrated here by 5-point
     * Gauss on 4000 intervals (error < 1e-15).  Tip and nodal angle must converge at
     * order >= 3.7 on uniform and graded meshes, the section angle (what the light sees,
     * O(dS^3) pointwise) at >= 2.7; a uniform kappa_s gives the arc to the error of the
     * 3-point Gauss rule (no longer to round-off, unlike quad_s = 1). */
    static const double X5[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                 0.5384693101056831, 0.9061798459386640};
    static const double W5[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                 0.4786286704993665, 0.2369268850561891};
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    p.quad_s = 2;
    const double L = p.L;
    double ex = 0.0, ey = 0.0;
    for (int k = 0; k < 4000; k++)
        for (int g = 0; g < 5; g++) {
            double s = (k + 0.5 + 0.5 * X5[g]) / 4000.0, w = 0.5 * W5[g] / 4000.0 * L;
            ex += w * (1.0 + mk_eps(s)) * cos(mk_theta(s));
            ey += w * (1.0 + mk_eps(s)) * sin(mk_theta(s));
        }
    const double xg[2] = {0.5 - 0.5 / sqrt(3.0), 0.5 + 0.5 / sqrt(3.0)};
    for (int g = 0; g < 2; g++) {
        double et[4], eth[4], eq[4], ei[4];
        for (int m = 0; m < 4; m++) {
            const int n = 4 << m;
            double S[65], eb[128], ks[128];
            make_mesh(S, n, L, g ? GRADE : 1.0);
            for (int e = 0; e < n; e++)
                for (int q = 0; q < 2; q++) {
                    double sq = (S[e] + xg[q] * (S[e + 1] - S[e])) / L;
                    ks[2 * e + q] = mk_kap(sq, L);
                    eb[2 * e + q] = mk_eps(sq);
                }
            lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
            ck_assert_ptr_nonnull(r);
            ck_assert_str_eq(r->method, "quasi-static-exact-f0-order4");
            ck_assert_int_eq(r->order_S, 4);
            ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
            et[m] = hypot(r->x[n] - ex, r->y[n] - ey) / L;
            /* between the nodes (shape output), at S_e + 0.3 dS_e of element n/2: the
             * exact position by the same 5-point Gauss rule on [0, S] */
            {
                const int e = n / 2;
                const double sS = (S[e] + 0.3 * (S[e + 1] - S[e])) / L;
                double px = 0.0, py = 0.0, x, y, th;
                for (int k = 0; k < 2000; k++)
                    for (int j = 0; j < 5; j++) {
                        double sj = sS * (k + 0.5 + 0.5 * X5[j]) / 2000.0, w = 0.5 * W5[j] * sS / 2000.0 * L;
                        px += w * (1.0 + mk_eps(sj)) * cos(mk_theta(sj));
                        py += w * (1.0 + mk_eps(sj)) * sin(mk_theta(sj));
                    }
                lce_rod_shape_at(r, e, 0.3, &x, &y, &th);
                ei[m] = hypot(x - px, y - py) / L;
                lce_rod_shape_at(r, e, 1.0, &x, &y, &th);   /* xi = 1: the next node */
                ck_assert_double_le(hypot(x - r->x[e + 1], y - r->y[e + 1]) / L, 1e-15);
                ck_assert_double_le(fabs(th - r->theta[e + 1]), 1e-15);
            }
            eth[m] = 0.0;
            eq[m] = 0.0;
            for (int i = 0; i <= n; i++) eth[m] = fmax(eth[m], fabs(r->theta[i] - mk_theta(S[i] / L)));
            for (int e = 0; e < n; e++)
                for (int q = 0; q < 2; q++) {
                    double sq = (S[e] + xg[q] * (S[e + 1] - S[e])) / L;
                    eq[m] = fmax(eq[m], fabs(r->theta_q[2 * e + q] - mk_theta(sq)));
                }
            lce_rod_free(r);
        }
        printf("closed form order 4 (%s): tip/L %.2e %.2e %.2e %.2e, theta %.2e .. %.2e, "
               "section theta %.2e .. %.2e\n", g ? "graded" : "uniform", et[0], et[1], et[2], et[3],
               eth[0], eth[3], eq[0], eq[3]);
        ck_assert_double_ge(log2(et[2] / et[3]), 3.7);
        ck_assert_double_ge(log2(eth[2] / eth[3]), 3.7);
        printf("closed form order 4 (%s): shape between nodes %.2e %.2e %.2e %.2e\n",
               g ? "graded" : "uniform", ei[0], ei[1], ei[2], ei[3]);
        fflush(stdout);
        ck_assert_double_ge(log2(eq[2] / eq[3]), 2.7);
        ck_assert_double_ge(log2(ei[2] / ei[3]), 3.7);
    }
    /* uniform curvature: the circular arc scaled by 1 + eps_bar */
    double S[41], eb[80], ks[80];
    make_mesh(S, 40, L, GRADE);
    const double k0 = 2 * PI - 0.3, e0 = -0.02;
    fill(ks, 80, k0 / L);
    fill(eb, 80, e0);
    lce_rod *r = lce_rod_alloc(&p, S, 40, NULL);
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
    double d = hypot(r->x[40] - (1 + e0) * L * sin(k0) / k0, r->y[40] - (1 + e0) * L * (1 - cos(k0)) / k0);
    /* 3-point Gauss on cos/sin of a linear angle: error per element dS (dS kappa)^6/2016000 */
    double bound = 0.0;
    for (int e = 0; e < 40; e++) bound += (S[e + 1] - S[e]) / L * pow((S[e + 1] - S[e]) / L * k0, 6) / 2016000.0;
    printf("closed form order 4, arc k0 L = %.3f: tip error %.2e L (3-point Gauss bound %.2e)\n", k0, d / L, bound);
    ck_assert_double_le(d / L, bound);
    ck_assert_double_le(fabs(r->E_el), 1e-24 * p.E * lce_inertia(&p) / L);   /* f = 0: round-off */
    lce_rod_free(r);
}
END_TEST

/* ---- elastic energy of the initial arc -------------------------------------------------- */

START_TEST(test_cf4_reject_restores_interpolation)
{
    /* The order-4 element interpolates between its nodes with the section inputs: after
     * lce_rod_reject the angle and shape between the nodes must again be those of the
     * accepted step, not of the rejected inputs with the accepted nodes. */
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    p.quad_s = 2;
    const int n = 6;
    double S[7], eb[12] = {0}, ks[12], ks2[12];
    make_mesh(S, n, p.L, 1.0);
    for (int k = 0; k < 2 * n; k++) {
        ks[k] = (1.0 + 0.3 * k) / p.L;
        ks2[k] = (5.0 - 0.7 * k) / p.L;
    }
    lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
    ck_assert_ptr_nonnull(r);
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
    lce_rod_accept(r);
    double th[3], x[3], y[3], ts[3];
    for (int k = 0; k < 3; k++) {
        th[k] = lce_rod_theta_at(r, 2, 0.25 * (k + 1));
        lce_rod_shape_at(r, 2, 0.25 * (k + 1), &x[k], &y[k], &ts[k]);
    }
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks2), LCE_OK);
    ck_assert_double_ne(lce_rod_theta_at(r, 2, 0.25), th[0]);
    lce_rod_reject(r);
    for (int k = 0; k < 3; k++) {
        double xx, yy, tt;
        lce_rod_shape_at(r, 2, 0.25 * (k + 1), &xx, &yy, &tt);
        ck_assert_double_eq(lce_rod_theta_at(r, 2, 0.25 * (k + 1)), th[k]);
        ck_assert_double_eq(xx, x[k]);
        ck_assert_double_eq(yy, y[k]);
        ck_assert_double_eq(tt, ts[k]);
    }
    fprintf(stderr, "cf4 reject: angle and shape between the nodes restored to the accepted step\n");
    lce_rod_free(r);
}
END_TEST

START_TEST(test_initial_energy)
{
    /* The arc of tip_angle0 is held at t = 0 with kappa_s = eps_bar = 0: before any step
     * E_el = EI kappa0^2 L / 2 (exact: the discrete curvature of the arc is kappa0). */
    double S[NS + 1];
    for (int dyn = 0; dyn < 2; dyn++)
        for (int g = 0; g < 2; g++) {
            lce_params p;
            base_params(&p, LCE_BC_CLAMPED_FREE, dyn);
            p.tip_angle0 = 0.7;
            make_mesh(S, NS, p.L, g ? GRADE : 1.0);
            lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
            ck_assert_ptr_nonnull(r);
            double want = 0.5 * p.E * lce_inertia(&p) * pow(p.tip_angle0 / p.L, 2) * p.L;
            ck_assert_msg(fabs(r->E_el / want - 1.0) <= 1e-12, "E_el %.15g want %.15g",
                          r->E_el, want);
            ck_assert_double_eq(r->E_kin, 0.0);
            lce_rod_reject(r);   /* before any accept: still the held arc */
            ck_assert_double_le(fabs(r->E_el / want - 1.0), 1e-12);
            lce_rod_free(r);
            base_params(&p, LCE_BC_CLAMPED_CLAMPED, dyn);
            p.tip_angle0 = 0.7;   /* ignored: clamped-clamped starts straight */
            r = lce_rod_alloc(&p, S, NS, NULL);
            ck_assert_double_eq(r->E_el, 0.0);
            lce_rod_free(r);
        }
}
END_TEST

/* ---- clamped-clamped stress ------------------------------------------------------------ */

START_TEST(test_cc_stress)
{
    double S[NS + 1], eb[NS], ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_CLAMPED, 0);
    const double ebv[] = {-0.01, -1e-4, 0.003};
    for (int g = 0; g < 2; g++) {
        make_mesh(S, NS, p.L, g ? GRADE : 1.0);
        lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
        ck_assert_ptr_nonnull(r);
        for (int k = 0; k < 3; k++) {
            fill(eb, NS, ebv[k]);
            fill(ks, NS, 0.0);
            ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
            double A = lce_area(&p), want = -p.E * ebv[k];
            for (int e = 0; e < NS; e++) {
                ck_assert_msg(fabs(r->fx[e] / A - want) <= 1e-10 * fabs(want),
                              "stress %.15g vs %.15g", r->fx[e] / A, want);
                ck_assert_double_le(fabs(r->fy[e]), 1e-10 * fabs(want) * A);
            }
            ck_assert_double_le(fabs(r->y[NS / 2]), 1e-14);
            lce_rod_accept(r);
        }
        lce_rod_free(r);
    }
}
END_TEST

/* ---- Jacobian vs central differences ------------------------------------------------- */

START_TEST(test_jacobian_fd)
{
    double S[NS + 1], eb[NS], ks[NS];
    int N = 5 * NS + 3;
    double *u = malloc((size_t)N * sizeof *u);
    for (int g = 0; g < 2; g++) {
        for (int dyn = 0; dyn < 2; dyn++) {
            lce_params p;
            base_params(&p, LCE_BC_CLAMPED_FREE, dyn);
            p.gravity = 9.81;
            p.damping = 3.0;
            p.tip_angle0 = 0.7;
            make_mesh(S, NS, p.L, g ? GRADE : 1.0);
            lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
            for (int e = 0; e < NS; e++) {
                eb[e] = -0.01 * sin(e);
                ks[e] = (1.0 + 0.5 * cos(0.3 * e)) / p.L;
            }
            double dt = dyn ? 2 * PI / omega1(&p) / 50 : 0.0;
            for (int k = 0; k < 3; k++) {   /* a nontrivial accepted state */
                ck_assert_int_eq(lce_rod_step(r, dt, eb, ks), LCE_OK);
                lce_rod_accept(r);
            }
            lce_rod_get_unknowns(r, u);
            srand(7);
            for (int i = 0; i < N; i++) {   /* off the solution, large forces */
                double z = (double)rand() / RAND_MAX - 0.5;
                u[i] += (i % 5 < 3 ? 0.05 : 300.0) * z;
            }
            double w = jac_check(r, dt, eb, ks, u);
            printf("jacobian vs FD (%s, %s mesh): max column rel. error %.2e\n",
                   dyn ? "dynamic" : "static", g ? "graded" : "uniform", w);
            ck_assert_double_le(w, 1e-6);
            lce_rod_free(r);
        }
    }
    free(u);
}
END_TEST

/* ---- quadratic convergence ------------------------------------------------------------ */

START_TEST(test_newton_quadratic)
{
    double S[NS + 1], eb[NS], ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    p.gravity = 50.0;  /* f != 0, so the problem is truly nonlinear */
    for (int g = 0; g < 2; g++) {
        make_mesh(S, NS, p.L, g ? GRADE : 1.0);
        lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
        r->true_newton = 1;   /* refactor at every iterate: the test is about Newton */
        for (int e = 0; e < NS; e++) { eb[e] = -0.005; ks[e] = 1.2 * (1 + 0.3 * sin(e)) / p.L; }
        ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
        ck_assert_int_eq(r->load_substeps, 1);
        int pairs = 0;
        double cmax = 0.0;
        printf("newton residuals (%s):", g ? "graded" : "uniform");
        for (int k = 0; k < r->n_hist; k++) printf(" %.2e", r->res_hist[k]);
        printf("\n");
        for (int k = 0; k + 1 < r->n_hist; k++) {
            double a = r->res_hist[k], b = r->res_hist[k + 1];
            if (a < 1e-2 && b > 1e-13) {   /* asymptotic range above round-off */
                double C = b / (a * a);
                if (C > cmax) cmax = C;
                pairs++;
            }
        }
        ck_assert_int_ge(pairs, 1);
        ck_assert_double_le(cmax, 50.0);
        ck_assert_double_le(r->residual, 1e-11);
        lce_rod_free(r);
    }
}
END_TEST

/* ---- dynamics helpers --------------------------------------------------------------- */

typedef struct {
    double t0, period;      /* first crossing, mean period by least squares */
    int crossings;
    double e0, emax_dev;    /* initial total energy, max |E - E0| */
    double tip_max;         /* max |r_tip| / L */
    double x, y, th;        /* tip state at the end */
    long iters;
    double us_per_step;
} dyn_out;

static double total_energy(const lce_rod *r) { return r->E_kin + r->E_el + r->E_grav; }

static void run_release(const lce_params *p, const double *S, int n, double dt, long steps,
                        dyn_out *o)
{
    double eb[1024], ks[1024];
    fill(eb, n, 0.0);
    fill(ks, n, 0.0);
    lce_rod *r = lce_rod_alloc(p, S, n, NULL);
    ck_assert_ptr_nonnull(r);
    memset(o, 0, sizeof *o);
    /* energy at release (eps_bar = kappa_s = 0, f = 0): EI kappa0^2 L / 2 */
    o->e0 = 0.5 * p->E * lce_inertia(p) * p->tip_angle0 * p->tip_angle0 / p->L;
    double yprev = r->y[n], sk = 0, st = 0, skk = 0, skt = 0;
    int nc = 0;
    clock_t c0 = clock();
    for (long k = 1; k <= steps; k++) {
        int rc = lce_rod_step(r, dt, eb, ks);
        ck_assert_msg(rc == LCE_OK, "step %ld: %s", k, lce_strerror(rc));
        lce_rod_accept(r);
        double y = r->y[n];
        if ((yprev < 0) != (y < 0) && k > 1) {
            double t = (k - 1 + yprev / (yprev - y)) * dt;  /* linear interpolation */
            if (nc == 0) o->t0 = t;
            /* crossings alternate: half a period apart */
            sk += nc; st += t; skk += (double)nc * nc; skt += nc * t;
            nc++;
        }
        yprev = y;
        double dev = fabs(total_energy(r) - o->e0);
        if (dev > o->emax_dev) o->emax_dev = dev;
        double tip = hypot(r->x[n], r->y[n]) / p->L;
        if (tip > o->tip_max) o->tip_max = tip;
    }
    o->us_per_step = 1e6 * (double)(clock() - c0) / CLOCKS_PER_SEC / (double)steps;
    if (nc >= 2) o->period = 2.0 * (nc * skt - sk * st) / (nc * skk - sk * sk);
    o->crossings = nc;
    o->x = r->x[n];
    o->y = r->y[n];
    o->th = r->theta[n];
    o->iters = r->newton_total;
    lce_rod_free(r);
}

/* ---- frequency -------------------------------------------------------------------------- */

START_TEST(test_cantilever_frequency)
{
    /* Release from a small arc (tip angle 1e-4): the tip crosses zero every half period.
     * Newmark (beta = 1/4) lengthens the period by ~ (w dt)^2/12 = 3.3e-4 at 100 steps
     * per period; the lumped-mass FE at n_s = 40 shortens it slightly; both are well inside
     * 0.1%.  Period = least-squares slope of the crossing times over 40 periods (the
     * higher modes excited by the arc shift single crossings). */
    double S[NS + 1];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 1);
    p.tip_angle0 = 1e-4;
    double T1 = 2 * PI / omega1(&p), dt = T1 / 100;
    for (int g = 0; g < 2; g++) {
        make_mesh(S, NS, p.L, g ? GRADE : 1.0);
        dyn_out o;
        run_release(&p, S, NS, dt, 4000, &o);
        double rel = o.period / T1 - 1.0;
        double newmark = pow(2 * PI / 100, 2) / 12;
        printf("frequency (%s): period/T1 - 1 = %.3e (Newmark elongation estimate %.2e, "
               "spatial %.2e), %d crossings, %.1f us/step, %.2f Newton it/step\n",
               g ? "graded" : "uniform", rel, newmark, rel - newmark, o.crossings,
               o.us_per_step, (double)o.iters / 4000);
        ck_assert_int_ge(o.crossings, 78);
        ck_assert_double_le(fabs(rel), 1e-3);
    }
}
END_TEST

/* ---- energy ------------------------------------------------------------------------------ */

START_TEST(test_lu_kept_across_ulp_dt)
{
    /* Steps that land on output times differ from dt by a few ulps; the Newmark Jacobian
     * then changes by ~1e-15 relative and its LU must be kept (it was refactored at every
     * such step).  Same release with dt fixed and with dt alternating dt (1 +- 4 eps):
     * the factorization counts must match to within 2, the tips to 1e-9 L. */
    double S[NS + 1], eb[NS], ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 1);
    p.tip_angle0 = 1e-3;   /* small motion: the Jacobian hardly changes, factors stay */
    make_mesh(S, NS, p.L, GRADE);
    fill(eb, NS, 0.0);
    fill(ks, NS, 0.0);
    const double dt = 2 * PI / omega1(&p) / 100;
    long nf[2];
    double tip[2][2];
    for (int v = 0; v < 2; v++) {
        lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
        ck_assert_ptr_nonnull(r);
        for (int k = 0; k < 300; k++) {
            double h = v ? dt * (1.0 + ((k % 2) ? 4.0 : -4.0) * 2.220446049250313e-16) : dt;
            ck_assert_int_eq(lce_rod_step(r, h, eb, ks), LCE_OK);
            lce_rod_accept(r);
        }
        nf[v] = r->n_factor;
        tip[v][0] = r->x[NS];
        tip[v][1] = r->y[NS];
        lce_rod_free(r);
    }
    printf("LU across ulp-jittered dt: %ld factorizations (fixed dt %ld) in 300 steps\n", nf[1], nf[0]);
    ck_assert_int_le(labs(nf[1] - nf[0]), 2);
    ck_assert_int_lt(nf[0], 30);
    ck_assert_double_le(hypot(tip[1][0] - tip[0][0], tip[1][1] - tip[0][1]) / p.L, 1e-9);
}
END_TEST

START_TEST(test_energy_small_1000_periods)
{
    /* Small amplitude: the discrete equations are linear to O(amplitude^2); the
     * trapezoidal rule conserves the quadratic energy of a linear system exactly. */
    double S[NS + 1];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 1);
    p.tip_angle0 = 1e-3;
    double T1 = 2 * PI / omega1(&p), dt = T1 / 100;
    make_mesh(S, NS, p.L, GRADE);
    dyn_out o;
    run_release(&p, S, NS, dt, 100000, &o);
    double rel = o.emax_dev / o.e0;
    printf("energy small amplitude, 1000 periods: max |E-E0|/E0 = %.2e (%.1f us/step)\n",
           rel, o.us_per_step);
    ck_assert_double_le(rel, 1e-6);
}
END_TEST

START_TEST(test_energy_large_release)
{
    double S[NS + 1];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 1);
    p.tip_angle0 = 1.0;
    double T1 = 2 * PI / omega1(&p);
    for (int g = 0; g < 2; g++) {
        make_mesh(S, NS, p.L, g ? GRADE : 1.0);
        const int spp[] = {100, 400};
        for (int k = 0; k < 2; k++) {
            dyn_out o;
            run_release(&p, S, NS, T1 / spp[k], 20L * spp[k], &o);
            double rel = o.emax_dev / o.e0;
            printf("energy release 1 rad (%s, %d steps/period, 20 periods): max |E-E0|/E0 = "
                   "%.2e, max tip |r|/L = %.4f\n", g ? "graded" : "uniform", spp[k], rel,
                   o.tip_max);
            ck_assert_double_le(o.tip_max, 1.0 + 1e-6);
            /* the scheme conserves energy to the Newton tolerance (measured 1.1e-11 .. 1.4e-10) */
            ck_assert_double_le(rel, 5e-10);
        }
    }
}
END_TEST

/* ---- smooth first-mode forcing ------------------------------------------------------- */

/* Curvature of the first cantilever mode at x = S/L (beta L = 1.8751): zero moment at the
 * free end, so a spontaneous curvature of this shape drives (nearly) the first mode only. */
static double kappa_mode1(double x)
{
    const double b = 1.87510407, sg = (cosh(b) + cos(b)) / (sinh(b) + sin(b));
    return 0.5 * (cosh(b * x) + cos(b * x) - sg * (sinh(b * x) + sin(b * x)));
}

/* Straight cantilever (dynamic) driven by kappa_s(S, t) = K kappa_mode1(S/L) w(t), with the
 * smooth pulse w = sin^2(pi t / T1) on [0, T1] and free vibration after: no jump in the
 * inputs and a C^1 start, so the higher modes respond quasi-statically only.  Records
 * the tip at every step into tip[2 * k], tip[2 * k + 1] (k = 1..steps) if not NULL. */
static void run_mode1(const lce_params *p, const double *S, int n, double K, double T1,
                      double dt, long steps, double *tip, dyn_out *o)
{
    double eb[1024], ks[1024];
    fill(eb, n, 0.0);
    lce_rod *r = lce_rod_alloc(p, S, n, NULL);
    ck_assert_ptr_nonnull(r);
    memset(o, 0, sizeof *o);
    for (long k = 1; k <= steps; k++) {
        double t = k * dt, w = t < T1 ? pow(sin(PI * t / T1), 2) : 0.0;
        for (int e = 0; e < n; e++) ks[e] = K * w * kappa_mode1(0.5 * (S[e] + S[e + 1]) / p->L);
        int rc = lce_rod_step(r, dt, eb, ks);
        ck_assert_msg(rc == LCE_OK, "step %ld: %s", k, lce_strerror(rc));
        lce_rod_accept(r);
        if (tip) { tip[2 * k] = r->x[n]; tip[2 * k + 1] = r->y[n]; }
        double a = fabs(r->y[n]) / p->L;
        if (a > o->tip_max) o->tip_max = a;
    }
    o->iters = r->newton_total;
    lce_rod_free(r);
}

/* max_k |tip_c(t_k) - tip_f(t_k)| / L, the fine run having `ratio` steps per coarse one */
static double max_tip_err(const double *tc, long mc, const double *tf, int ratio, double L)
{
    double e = 0.0;
    for (long k = 1; k <= mc; k++) {
        double d = hypot(tc[2 * k] - tf[2 * k * ratio], tc[2 * k + 1] - tf[2 * k * ratio + 1]);
        if (d > e) e = d;
    }
    return e / L;
}

/* ---- order in dt ------------------------------------------------------------------------ */

START_TEST(test_order_dt)
{
    /* Smooth first-mode forcing (run_mode1), max over time of the tip error against a
     * run with 8x smaller dt (Richardson: the reference's own error is ~1/64 of the
     * finest).  A single-instant error of the arc release showed an apparent order ~4:
     * the errors of the higher modes excited by the release cancel at a given instant. */
    double S[NS + 1];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 1);
    double T1 = 2 * PI / omega1(&p), K = 0.6 / p.L;
    make_mesh(S, NS, p.L, GRADE);
    const int m0 = 50, R = 8, mf = m0 * 4 * R;
    double *tf = malloc(sizeof(double) * 2 * (size_t)(2 * mf + 1));
    double *tc = malloc(sizeof(double) * 2 * (size_t)(2 * mf + 1));
    ck_assert(tf && tc);
    dyn_out o;
    run_mode1(&p, S, NS, K, T1, T1 / mf, 2L * mf, tf, &o);
    double err[3];
    for (int k = 0; k < 3; k++) {
        int m = m0 << k;
        run_mode1(&p, S, NS, K, T1, T1 / m, 2L * m, tc, &o);
        err[k] = max_tip_err(tc, 2L * m, tf, mf / m, p.L);
    }
    double p1 = log2(err[0] / err[1]), p2 = log2(err[1] / err[2]);
    printf("order in dt (first-mode forcing, max over 2 T1, tip amplitude %.3f L): errors "
           "%.3e %.3e %.3e -> orders %.3f %.3f\n", o.tip_max, err[0], err[1], err[2], p1, p2);
    ck_assert_double_ge(p1, 1.9);
    ck_assert_double_le(p1, 2.1);
    ck_assert_double_ge(p2, 1.9);
    ck_assert_double_le(p2, 2.1);
    free(tf);
    free(tc);
}
END_TEST

/* ---- steps far above the axial period ------------------------------------------------ */

START_TEST(test_hard_large_dt)
{
    /* Axial period T_ax = 4 L / sqrt(E/rho); here T1/T_ax ~ 770.
     * (1) Stability at dt = T1/40 (~19 axial periods), 1 rad release, 100 periods: the
     *     scheme conserves energy to the Newton tolerance (file header of rod.c), so the
     *     bound is 1e-8 relative, and the tip stays inside |r| <= L.
     * (2) Bending accuracy at dt = T1/100 (~8 axial periods) with the smooth first-mode
     *     forcing: average-acceleration Newmark is exact in amplitude and lags in phase
     *     by (w dt)^2/12 per radian, so the max tip error over [0, 3 T1] is bounded by
     *     A w1 t (w1 dt)^2 / 12 with A the tip amplitude; asserted with safety factor 2
     *     against a T1/800 reference.  The same bound holds at T1/40.
     * (3) Why the 1 rad arc release at T1/40 is inaccurate (4e-2 L after one period):
     *     releasing the arc excites the higher bending modes (w2 = 6.3 w1, w3 = 17.5 w1),
     *     whose phase error (w_k dt)^2/12 is 39 and 300 times larger and which T1/40
     *     does not resolve (w3 dt = 2.7); the axial mode is not the cause (the
     *     smooth start has the same axial stiffness).  Shown by the release error
     *     exceeding the first-mode bound several times while the smooth start meets it. */
    double S[NS + 1];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 1);
    p.tip_angle0 = 1.0;
    double T1 = 2 * PI / omega1(&p), w1 = omega1(&p), Tax = 4 * p.L / sqrt(p.E / p.rho);
    make_mesh(S, NS, p.L, GRADE);
    /* (1) */
    dyn_out lng;
    run_release(&p, S, NS, T1 / 40, 4000, &lng);
    double rel = lng.emax_dev / lng.e0;
    ck_assert_double_ge(T1 / 40 / Tax, 15.0);
    ck_assert_double_le(rel, 1e-8);
    ck_assert_double_le(lng.tip_max, 1.0 + 1e-6);
    /* (2) */
    lce_params q = p;
    q.tip_angle0 = 0.0;
    const int mf = 800, nper = 3;
    double *tf = malloc(sizeof(double) * 2 * (size_t)(nper * mf + 1));
    double *tc = malloc(sizeof(double) * 2 * (size_t)(nper * mf + 1));
    ck_assert(tf && tc);
    dyn_out ref, o;
    run_mode1(&q, S, NS, 0.6 / p.L, T1, T1 / mf, (long)nper * mf, tf, &ref);
    const int spp[] = {100, 40};
    double ratio[2];
    for (int k = 0; k < 2; k++) {
        double dt = T1 / spp[k];
        run_mode1(&q, S, NS, 0.6 / p.L, T1, dt, (long)nper * spp[k], tc, &o);
        double err = max_tip_err(tc, (long)nper * spp[k], tf, mf / spp[k], p.L);
        double bound = ref.tip_max * w1 * nper * T1 * pow(w1 * dt, 2) / 12;
        ratio[k] = err / bound;
        printf("hard case, smooth first-mode start, dt = T1/%d = %.1f axial periods: max tip "
               "error %.2e L, phase bound %.2e L (ratio %.2f), %.2f Newton it/step\n", spp[k],
               dt / Tax, err, bound, ratio[k], (double)o.iters / (nper * spp[k]));
        ck_assert_double_le(err, 2.0 * bound);
    }
    ck_assert_double_ge(T1 / 100 / Tax, 5.0);
    /* (3) arc release, one period at T1/40, against T1/800 */
    dyn_out rr, r40;
    run_release(&p, S, NS, T1 / 800, 800, &rr);
    run_release(&p, S, NS, T1 / 40, 40, &r40);
    double erel = hypot(r40.x - rr.x, r40.y - rr.y) / p.L;
    double amp = 1.0 - cos(1.0);   /* tip y amplitude of the 1 rad arc / L */
    double brel = amp * w1 * T1 * pow(w1 * T1 / 40, 2) / 12;
    printf("hard case, 1 rad release at dt = T1/40 = %.1f axial periods: tip error after T1 "
           "%.2e L = %.1f x first-mode phase bound; energy over 100 periods %.2e, %.2f Newton "
           "it/step\n", T1 / 40 / Tax, erel, erel / brel, rel, (double)lng.iters / 4000);
    ck_assert_double_ge(erel, 3.0 * brel);   /* the release is not first-mode dominated */
    ck_assert_double_le(ratio[1], 1.0 / 3.0 * erel / brel);  /* smooth start: it is */
    free(tf);
    free(tc);
}
END_TEST

/* ---- gravity --------------------------------------------------------------------------- */

START_TEST(test_gravity)
{
    double S[NS + 1], eb[NS], ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    double A = lce_area(&p), I = lce_inertia(&p);
    /* g with q L^3/(EI) = 1e-4: geometric nonlinearity ~ 1e-8 relative */
    p.gravity = 1e-4 * p.E * I / (p.rho * A * pow(p.L, 3));
    double want = p.rho * A * p.gravity * pow(p.L, 4) / (8 * p.E * I);
    fill(eb, NS, 0.0);
    fill(ks, NS, 0.0);
    for (int g = 0; g < 2; g++) {
        make_mesh(S, NS, p.L, g ? GRADE : 1.0);
        lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
        ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
        double rel = -r->y[NS] / want - 1.0;
        printf("gravity (%s): tip deflection / (q L^4/8EI) - 1 = %.3e\n",
               g ? "graded" : "uniform", rel);
        /* the linear-theta element is exact for this load (cubic-free): measured -1.25e-10,
         * the geometric nonlinearity of q L^3/(EI) = 1e-4 */
        ck_assert_double_le(fabs(rel), 5e-10);
        /* clamp reaction carries the weight */
        ck_assert_double_le(fabs(r->fy[0] + p.rho * A * p.gravity * (p.L - S[1] / 2)),
                            1e-9 * p.rho * A * p.gravity * p.L);
        lce_rod_free(r);
    }
}
END_TEST

/* ---- gravity, large deflection: the force terms of the rotation equation --------------- */

/* The elastica of a cantilever under its own weight q = rho A g (the independent answer):
 *   theta' = M/EI,  M' = lambda q (L - S) cos(theta)    (eq. 9 with f = -q (L - S) e2)
 *   r' = lambda t(theta),  lambda = 1 + N/EA,  N = f.t = -q (L - S) sin(theta)
 * theta(0) = 0, M(L) = 0: shooting on M(0) with RK4 (n steps), secant iteration.  Tip. */
static void elastica_rhs(double S, const double *y, double *dy, double L, double q, double EI,
                         double EA)
{
    double lam = 1.0 - q * (L - S) * sin(y[0]) / EA;
    dy[0] = y[1] / EI;
    dy[1] = lam * q * (L - S) * cos(y[0]);
    dy[2] = lam * cos(y[0]);
    dy[3] = lam * sin(y[0]);
}

static double elastica_shoot(double M0, double L, double q, double EI, double EA, int n, double *tip)
{
    double y[4] = {0.0, M0, 0.0, 0.0}, h = L / n;
    for (int i = 0; i < n; i++) {
        double S = i * h, k1[4], k2[4], k3[4], k4[4], t[4];
        elastica_rhs(S, y, k1, L, q, EI, EA);
        for (int c = 0; c < 4; c++) t[c] = y[c] + 0.5 * h * k1[c];
        elastica_rhs(S + 0.5 * h, t, k2, L, q, EI, EA);
        for (int c = 0; c < 4; c++) t[c] = y[c] + 0.5 * h * k2[c];
        elastica_rhs(S + 0.5 * h, t, k3, L, q, EI, EA);
        for (int c = 0; c < 4; c++) t[c] = y[c] + h * k3[c];
        elastica_rhs(S + h, t, k4, L, q, EI, EA);
        for (int c = 0; c < 4; c++) y[c] += h / 6 * (k1[c] + 2 * k2[c] + 2 * k3[c] + k4[c]);
    }
    tip[0] = y[2];
    tip[1] = y[3];
    return y[1];                 /* M(L): zero at the solution */
}

static void elastica_tip(double L, double q, double EI, double EA, double *tip)
{
    double a = -0.5 * q * L * L, b = -0.4 * q * L * L;   /* M(0) = -q L^2/2 when straight */
    double fa = elastica_shoot(a, L, q, EI, EA, 4000, tip), fb = elastica_shoot(b, L, q, EI, EA, 4000, tip);
    for (int it = 0; it < 60 && fabs(fb) > 1e-15 * q * L * L; it++) {
        double c = b - fb * (b - a) / (fb - fa);
        a = b; fa = fb;
        b = c; fb = elastica_shoot(b, L, q, EI, EA, 4000, tip);
    }
    elastica_shoot(b, L, q, EI, EA, 4000, tip);
}

START_TEST(test_gravity_large_deflection)
{
    /* q L^3/(EI) = 3: the tip sinks by ~0.3 L and turns by ~0.4 rad, so the force term
     * lambda (t x f).e3 of the rotation rows carries the answer (the closed-form and the
     * small-deflection tests have f = 0 or a linear response).  Newton on n_s = 10, 20, 40
     * against the elastica: second order (measured 2.00), and the error at n_s = 40. */
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    const double A = lce_area(&p), EI = p.E * lce_inertia(&p), EA = p.E * A;
    p.gravity = 3.0 * EI / (p.rho * A * pow(p.L, 3));
    double ex[2];
    elastica_tip(p.L, p.rho * A * p.gravity, EI, EA, ex);
    double S[81], eb[80] = {0}, ks[80] = {0}, err[3];
    for (int k = 0; k < 3; k++) {
        int n = 10 << k;
        make_mesh(S, n, p.L, 1.0);
        lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
        ck_assert_ptr_nonnull(r);
        ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
        err[k] = hypot(r->x[n] - ex[0], r->y[n] - ex[1]) / p.L;
        lce_rod_free(r);
    }
    double o1 = log2(err[0] / err[1]), o2 = log2(err[1] / err[2]);
    printf("gravity q L^3/EI = 3: elastica tip (%.6f, %.6f) L; Newton tip error %.3e %.3e %.3e L "
           "(n_s = 10, 20, 40), orders %.3f %.3f\n", ex[0] / p.L, ex[1] / p.L, err[0], err[1],
           err[2], o1, o2);
    ck_assert_double_lt(ex[1], -0.2 * p.L);
    ck_assert_double_ge(o1, 1.9);
    ck_assert_double_ge(o2, 1.9);
    ck_assert_double_le(o1, 2.1);
    ck_assert_double_le(o2, 2.1);
    ck_assert_double_le(err[2], 1.3e-5);   /* measured 1.10e-5 */
}
END_TEST

/* ---- damping -------------------------------------------------------------------------- */

START_TEST(test_damping_energy_and_decay_rate)
{
    /* damping = c [1/s]: force -c rho A v per length on the translations.  Independent
     * answers: (1) each step removes exactly the work of that force on the step's mean
     * velocity, dt c int rho A |v_mid|^2 dS with v linear on the elements (what the
     * consistent mass integrates): the energy-conserving step makes it exact up to the
     * Newton tolerance; (2) a mass-proportionally damped mode decays as e^{-c t/2}
     * (rotary inertia, undamped, is (h/L)^2 small): the first mode, excited by the smooth
     * forcing of run_mode1 over [0, T1] and then free for 30 periods, least squares of
     * ln|y_tip| at its peaks, against c/2 with the trapezoidal rule's own factor
     * 1/(1 + (w dt/2)^2). */
    double S[NS + 1], eb[NS] = {0}, ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 1);
    p.damping = 3.0;
    const double T1 = 2 * PI / omega1(&p), dt = T1 / 100, rA = p.rho * lce_area(&p);
    const double K = 1e-3 / p.L;
    make_mesh(S, NS, p.L, GRADE);
    lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
    ck_assert_ptr_nonnull(r);
    double x0[NS + 1], y0[NS + 1], E0 = r->E_kin + r->E_el, worst = 0.0, Dmax = 0.0;
    double sk = 0, st = 0, skk = 0, skt = 0, yp = 0, ypp = 0;
    int np = 0;
    for (int k = 1; k <= 3200; k++) {
        double t = k * dt, wgt = t < T1 ? pow(sin(PI * t / T1), 2) : 0.0;
        for (int e = 0; e < NS; e++) ks[e] = K * wgt * kappa_mode1(0.5 * (S[e] + S[e + 1]) / p.L);
        memcpy(x0, r->x, sizeof x0);
        memcpy(y0, r->y, sizeof y0);
        ck_assert_int_eq(lce_rod_step(r, dt, eb, ks), LCE_OK);
        lce_rod_accept(r);
        double E1 = r->E_kin + r->E_el;
        if (t > T1 + dt) {   /* free: the energy balance holds with fixed inputs */
            double D = 0.0;   /* dt c int rho A |v_mid|^2 dS, v_mid = (r_{n+1} - r_n)/dt */
            for (int e = 0; e < NS; e++) {
                double ax = (r->x[e] - x0[e]) / dt, ay = (r->y[e] - y0[e]) / dt;
                double bx = (r->x[e + 1] - x0[e + 1]) / dt, by = (r->y[e + 1] - y0[e + 1]) / dt;
                D += rA * (S[e + 1] - S[e]) * (ax * ax + ay * ay + ax * bx + ay * by + bx * bx + by * by) / 3.0;
            }
            D *= dt * p.damping;
            worst = fmax(worst, fabs(E1 - E0 + D));
            Dmax = fmax(Dmax, D);
        }
        E0 = E1;
        double y = r->y[NS];   /* a peak of |y| at the previous step: parabola through 3 */
        if (t > 2 * T1 && fabs(yp) >= fabs(ypp) && fabs(yp) > fabs(y)) {
            double den = ypp - 2 * yp + y, off = den != 0 ? 0.5 * (ypp - y) / den : 0.0;
            double tpk = (k - 1 + off) * dt, apk = fabs(yp - 0.25 * (ypp - y) * off);
            sk += tpk; st += log(apk); skk += tpk * tpk; skt += tpk * log(apk);
            np++;
        }
        ypp = yp;
        yp = y;
    }
    lce_rod_free(r);
    double rate = -(np * skt - sk * st) / (np * skk - sk * sk);
    double w = omega1(&p), want = 0.5 * p.damping / (1.0 + 0.25 * w * w * dt * dt);
    printf("damping c = %g /s: energy per step vs dt c int rho A |v|^2: worst %.2e of the "
           "largest decrement %.2e J; first-mode decay rate %.6f /s over %d peaks, c/2 with the "
           "trapezoidal factor %.6f (rel. %.2e)\n", p.damping, worst / Dmax, Dmax, rate, np,
           want, rate / want - 1.0);
    fflush(stdout);
    ck_assert_int_ge(np, 55);
    ck_assert_double_le(worst, 5e-8 * Dmax);      /* measured 1.0e-8 */
    ck_assert_double_le(fabs(rate / want - 1.0), 1e-5);   /* measured 1.5e-6 */
}
END_TEST

/* ---- failures, reject -------------------------------------------------------------------- */

START_TEST(test_failures_and_reject)
{
    double S[NS + 1], eb[NS], ks[NS];
    lce_params p;
    base_params(&p, LCE_BC_CLAMPED_FREE, 0);
    make_mesh(S, NS, p.L, 1.0);
    ck_assert_ptr_null(lce_rod_alloc(&p, S, 0, NULL));
    double Sbad[3] = {0, 0, p.L};
    ck_assert_ptr_null(lce_rod_alloc(&p, Sbad, 2, NULL));
    lce_rod *r = lce_rod_alloc(&p, S, NS, NULL);
    fill(eb, NS, 0.0);
    fill(ks, NS, 1.0 / p.L);
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
    lce_rod_accept(r);
    double y0 = r->y[NS];
    ks[3] = NAN;
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_ENAN);
    lce_rod_reject(r);
    ck_assert_double_eq(r->y[NS], y0);
    fill(ks, NS, 2.0 / p.L);
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
    ck_assert_double_ne(r->y[NS], y0);
    lce_rod_reject(r);
    ck_assert_double_eq(r->y[NS], y0);
    /* a spontaneous contraction past -100 % (eps_bar = -1.5): the closed form still solves
     * the discrete equations, the arc scaled by the stretch 1 + eps_bar = -0.5 (the beam
     * turned inside out -- unphysical, and not refused by the rod: eq. (1) keeps
     * |eps_p| < 1 for C_ch, C_th in range) */
    fill(ks, NS, 1.0 / p.L);
    fill(eb, NS, -1.5);
    ck_assert_int_eq(lce_rod_step(r, 0.0, eb, ks), LCE_OK);
    ck_assert_double_le(hypot(r->x[NS] + 0.5 * p.L * sin(1.0), r->y[NS] + 0.5 * p.L * (1 - cos(1.0))) / p.L, 1e-12);
    lce_rod_free(r);
}
END_TEST

static Suite *rod_suite(void)
{
    Suite *s = suite_create("rod");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_arc_exact);
    tcase_add_test(tc, test_exact_vs_newton);
    tcase_add_test(tc, test_exact_cf4_order);
    tcase_add_test(tc, test_cf4_reject_restores_interpolation);
    tcase_add_test(tc, test_lu_kept_across_ulp_dt);
    tcase_add_test(tc, test_initial_energy);
    tcase_add_test(tc, test_cc_stress);
    tcase_add_test(tc, test_jacobian_fd);
    tcase_add_test(tc, test_newton_quadratic);
    tcase_add_test(tc, test_gravity);
    tcase_add_test(tc, test_gravity_large_deflection);
    tcase_add_test(tc, test_damping_energy_and_decay_rate);
    tcase_add_test(tc, test_failures_and_reject);
    tcase_add_test(tc, test_cantilever_frequency);
    tcase_add_test(tc, test_energy_large_release);
    tcase_add_test(tc, test_order_dt);
    tcase_add_test(tc, test_hard_large_dt);
    tcase_add_test(tc, test_energy_small_1000_periods);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(rod_suite());
}
