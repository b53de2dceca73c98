/* test_galpha.c -- the generalized-alpha time integrator of the rod (rod_ga.c, rod_ec.c):
 *   - rho_inf = 1 is the energy-conserving step (coefficients exact; bit-identical
 *     scenes are test_regress's);
 *   - a small-amplitude vibration in the first discrete bending mode decays per step by
 *     the spectral radius of Chung-Hulbert's amplification matrix at Omega = omega_1 dt
 *     and turns by its argument (the 3 x 3 matrix built and solved here, LAPACKE dgeev:
 *     an independent answer), and the ledger's W_num is the energy that decay removes;
 *   - second order in time at large amplitude (first-mode forcing, tip ~0.3 L) for
 *     rho_inf = 0.8, 0.5, 0;
 *   - the unresolved high bending/rotation modes of the oscill scene are damped: the
 *     step-to-step jitter of the nodal angles drops. */
#include <check.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_error.h"
#include "rod_impl.h"
#include "util_check.h"
#include "util_rod.h"
#include "util_scene.h"

#define PI 3.14159265358979323846

START_TEST(test_ga_coefficients)
{
    /* rho_inf = 1: am = af = 1/2, gamma = 1/2, beta = 1/4, and every coefficient that
     * brings in a_n or the n+1-af geometry exactly 0 (rod_ga.c: the old step's
     * arithmetic); rho_inf < 1: Chung-Hulbert's relations. */
    rod_ga g;
    rod_ga_set(&g, 1.0);
    ck_assert(g.am == 0.5 && g.af == 0.5 && g.gamma == 0.5 && g.beta == 0.25);
    ck_assert(g.ca == 0.0 && g.kva == 0.0 && g.kvv == 0.0 && g.cg == 0.0 && g.va == 0.0);
    ck_assert(g.cM == 2.0 && g.cv == 1.0 && g.cf == 0.5 && g.rf == 1.0 && g.cN == 2.0 && g.cN0 == 1.0);
    ck_assert(g.vq == 2.0 && g.vv == -1.0 && !g.uses_a);
    for (double rho = 0.0; rho < 0.99; rho += 0.25) {
        rod_ga_set(&g, rho);
        ck_assert_double_eq_tol(g.am, (2 * rho - 1) / (rho + 1), 1e-15);
        ck_assert_double_eq_tol(g.af, rho / (rho + 1), 1e-15);
        ck_assert_double_eq_tol(g.gamma, 0.5 - g.am + g.af, 1e-15);
        ck_assert_double_eq_tol(g.beta, 0.25 * pow(1 - g.am + g.af, 2), 1e-15);
        ck_assert(g.uses_a);
    }
}
END_TEST

/* Chung-Hulbert's amplification matrix of the undamped oscillator at Omega for state
 * (q, dt v, dt^2 a): L x_{n+1} = R x_n; its principal eigenvalue (largest modulus) into
 * *mod, *arg. */
static void ch_principal(double rho, double Om, double *mod, double *arg)
{
    const double am = (2 * rho - 1) / (rho + 1), af = rho / (rho + 1);
    const double gm = 0.5 - am + af, b = 0.25 * (1 - am + af) * (1 - am + af);
    double L[9] = {1, 0, Om * Om * (1 - af), 0, 1, 0, -b, -gm, 1 - am};   /* column-major */
    double R[9] = {1, 0, -Om * Om * af, 1, 1, 0, 0.5 - b, 1 - gm, -am};
    lapack_int ipiv[3];
    ck_assert_int_eq(LAPACKE_dgesv(LAPACK_COL_MAJOR, 3, 3, L, 3, ipiv, R, 3), 0);
    double wr[3], wi[3];
    ck_assert_int_eq(LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', 3, R, 3, wr, wi, NULL, 1, NULL, 1), 0);
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (hypot(wr[i], wi[i]) > hypot(wr[k], wi[k])) k = i;
    *mod = hypot(wr[k], wi[k]);
    *arg = fabs(atan2(wi[k], wr[k]));
}

START_TEST(test_ga_mode1_decay)
{
    /* Release from the first discrete mode (amplitude 1e-6 L: linear to ~1e-12), 20 steps
     * per period (Omega = 0.31, where rho_inf < 1 damps measurably), 12 periods.  From
     * the tip history after the first period (the spurious root, |lambda_3| <= 0.5, has
     * died out): the amplification root by Prony's two-term recurrence, against the
     * principal root |lambda| e^{i phi} of Chung-Hulbert's matrix at Omega = omega_1 dt
     * (decay per step 1 - |lambda|, turn phi); the ledger's W_num per period, from the
     * least-squares rate of ln(E0 - W_num) over periods 2..12 (the energy's oscillation
     * within a period averages out), against what the root removes, 1 - |lambda|^(2 N)
     * of the energy, N = 2 pi/phi steps. */
    lce_params p;
    lce_params_defaults(&p);
    p.bc = LCE_BC_CLAMPED_FREE;
    p.inertia = 1;
    const int n = 40, N = 5 * n + 3, spp = 20, per = 12, K = per * spp;
    double S[41], om[1], *sh = malloc(sizeof(double) * N), z[40] = {0};
    double *y = malloc(sizeof(double) * (K + 1)), *wn = malloc(sizeof(double) * (K + 1));
    ck_assert(sh && y && wn);
    rod_mesh(S, n, p.L, 1.0);
    rod_modes(&p, S, n, 1, 0, om, sh);
    const double dt = 2 * PI / om[0] / spp, Om = om[0] * dt;
    static const double RHO[3] = {0.8, 0.5, 0.0};
    for (int c = 0; c < 3; c++) {
        p.rho_inf = RHO[c];
        lce_rod *r = lce_rod_alloc(&p, S, n, NULL);
        ck_assert_ptr_nonnull(r);
        rod_set_mode(r, sh, 1e-6);
        const double E0 = r->E_kin + r->E_el;
        y[0] = r->y[n];
        wn[0] = 0.0;
        for (int k = 1; k <= K; k++) {
            ck_assert_int_eq(lce_rod_step(r, dt, z, z), LCE_OK);
            lce_rod_accept(r);
            y[k] = r->y[n];
            wn[k] = r->W_num;
        }
        double mod, arg, mod_h, arg_h;
        ch_principal(RHO[c], Om, &mod, &arg);
        fit_prony(y, K + 1, spp, &mod_h, &arg_h);
        /* rate of ln(E0 - W_num) per step by least squares over steps spp..K */
        double st = 0, sw = 0, stt = 0, stw = 0;
        int m = 0;
        for (int k = spp; k <= K; k++, m++) {
            const double l = log(E0 - wn[k]);
            st += k; sw += l; stt += (double)k * k; stw += k * l;
        }
        const double slope = (m * stw - st * sw) / (m * stt - st * st), Np = 2 * PI / arg;
        const double per_h = 1 - pow(mod, 2 * Np), per_m = 1 - exp(slope * Np);
        fprintf(stderr, "generalized-alpha rho_inf %.1f, Omega %.4f: decay per step %.5e (Chung-Hulbert "
                "%.5e: %.2e), turn per step %.6f (%.6f: %.2e); W_num per period %.4e E (%.4e E: %.2e)\n",
                RHO[c], Om, 1 - mod_h, 1 - mod, (1 - mod_h) / (1 - mod) - 1, arg_h, arg, arg_h / arg - 1,
                per_m, per_h, per_m / per_h - 1);
        ck_assert_double_le(fabs((1 - mod_h) / (1 - mod) - 1), 1e-6);
        ck_assert_double_le(fabs(arg_h / arg - 1), 1e-9);
        ck_assert_double_le(fabs(per_m / per_h - 1), 1e-2);
        lce_rod_free(r);
    }
    free(sh);
    free(y);
    free(wn);
}
END_TEST

/* ---- order in time at large amplitude ----------------------------------------------- */

/* Curvature of the first cantilever mode at x = S/L: zero moment at the free end. */
static double kappa_mode1(double x)
{
    const double b = 1.87510407, sg = (cosh(b) + cos(b)) / (sinh(b) + sin(b));
    return 0.5 * (cosh(b * x) + cos(b * x) - sg * (sinh(b * x) + sin(b * x)));
}

/* Straight cantilever driven by kappa_s = K kappa_mode1(S/L) sin^2(pi t/T1) on [0, T1],
 * free after (C^1 start: the higher modes respond quasi-statically); tip at every step. */
static void run_forced(const lce_params *p, const double *S, int n, double K, double T1, double dt,
                       long steps, double *tip, double *tipmax)
{
    double eb[64] = {0}, ks[64];
    lce_rod *r = lce_rod_alloc(p, S, n, NULL);
    ck_assert_ptr_nonnull(r);
    *tipmax = 0.0;
    for (long k = 1; k <= steps; k++) {
        const double t = k * dt, w = t < T1 ? pow(sin(PI * t / T1), 2) : 0.0;
        for (int e = 0; e < n; e++) ks[e] = K * w * kappa_mode1(0.5 * (S[e] + S[e + 1]) / p->L);
        ck_assert_int_eq(lce_rod_step(r, dt, eb, ks), LCE_OK);
        lce_rod_accept(r);
        tip[2 * k] = r->x[n];
        tip[2 * k + 1] = r->y[n];
        *tipmax = fmax(*tipmax, fabs(r->y[n]) / p->L);
    }
    lce_rod_free(r);
}

START_TEST(test_ga_order)
{
    /* Max over 2 T1 of the tip error against a run with 8x smaller dt (its own error
     * ~1/64 of the finest), dt = T1/50, T1/100, T1/200; 20 elements, graded.  Observed
     * orders must be 2 (1.85-2.15). */
    lce_params p;
    lce_params_defaults(&p);
    p.bc = LCE_BC_CLAMPED_FREE;
    p.inertia = 1;
    const int n = 20;
    double S[21];
    rod_mesh(S, n, p.L, 10.0);
    const double T1 = 2 * PI / (1.8751 * 1.8751 * sqrt(p.E * lce_inertia(&p) / (p.rho * lce_area(&p) * pow(p.L, 4))));
    const double K = 0.6 / p.L;
    const int m0 = 50, R = 8, mf = m0 * 4 * R;
    double *tf = malloc(sizeof(double) * 2 * (size_t)(2 * mf + 1)), *tc = malloc(sizeof(double) * 2 * (size_t)(2 * mf + 1));
    ck_assert(tf && tc);
    static const double RHO[3] = {0.8, 0.5, 0.0};
    for (int c = 0; c < 3; c++) {
        p.rho_inf = RHO[c];
        double tmax, err[3];
        run_forced(&p, S, n, K, T1, T1 / mf, 2L * mf, tf, &tmax);
        for (int k = 0; k < 3; k++) {
            const int m = m0 << k, ratio = mf / m;
            run_forced(&p, S, n, K, T1, T1 / m, 2L * m, tc, &tmax);
            double e = 0.0;
            for (long j = 1; j <= 2L * m; j++)
                e = fmax(e, hypot(tc[2 * j] - tf[2 * j * ratio], tc[2 * j + 1] - tf[2 * j * ratio + 1]));
            err[k] = e / p.L;
        }
        const double p1 = log2(err[0] / err[1]), p2 = log2(err[1] / err[2]);
        fprintf(stderr, "generalized-alpha rho_inf %.1f order in dt (first-mode forcing, tip %.3f L): "
                "errors %.3e %.3e %.3e -> orders %.3f %.3f\n", RHO[c], tmax, err[0], err[1], err[2], p1, p2);
        ck_assert_double_ge(p1, 1.85);
        ck_assert_double_le(p1, 2.15);
        ck_assert_double_ge(p2, 1.85);
        ck_assert_double_le(p2, 2.15);
    }
    free(tf);
    free(tc);
}
END_TEST

/* ---- the unresolved modes of oscill -------------------------------------------------- */

typedef struct {
    int n, k;
    double *th;               /* [5][n+1] nodal angles of the last five steps */
    double sum, mx;
    long cnt;
} jit_ctx;

/* Step-to-step jitter of the nodal angles: the fourth difference over five steps, / 16
 * (a period-2 ringing of amplitude J gives 16 J; the smooth motion (w dt)^4 theta ~ 1e-5
 * rad at the oscill tip). */
static void jitter_probe(const lce_split *s, void *vc)
{
    jit_ctx *c = vc;
    const int m = c->n + 1;
    memmove(c->th, c->th + m, sizeof(double) * 4 * (size_t)m);
    memcpy(c->th + 4 * m, s->rod->theta, sizeof(double) * (size_t)m);
    if (++c->k < 5) return;
    for (int i = 0; i < m; i++) {
        const double *t = c->th + i;
        const double d4 = fabs(t[0] - 4 * t[m] + 6 * t[2 * m] - 4 * t[3 * m] + t[4 * m]) / 16;
        c->sum += d4 * d4;
        c->mx = fmax(c->mx, d4);
        c->cnt++;
    }
}

START_TEST(test_ga_oscill_jitter)
{
    /* oscill, 1 s, at its defaults (dt = 5e-4): the energy-conserving step keeps the
     * bending/rotation modes the step cannot resolve, which ring from step to step; with
     * rho_inf < 1 they are damped.  RMS and max over nodes and steps of the jitter. */
    static const char *const RHO[3] = {"rho_inf=1", "rho_inf=0.8", "rho_inf=0.5"};
    double rms[3];
    for (int c = 0; c < 3; c++) {
        lce_params p;
        load(&p, "oscill");
        set(&p, RHO[c]);
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        jit_ctx j = {p.n_s, 0, calloc(5 * (size_t)(p.n_s + 1), sizeof(double)), 0, 0, 0};
        ck_assert_ptr_nonnull(j.th);
        ck_assert_int_eq(run_to(s, 1.0, jitter_probe, &j), LCE_OK);
        rms[c] = sqrt(j.sum / j.cnt);
        fprintf(stderr, "oscill 1 s, %s: nodal angle jitter rms %.3e rad, max %.3e rad; rod calls "
                "per step %.3f, Newton iterations per step %.2f\n", RHO[c], rms[c], j.mx,
                (double)s->st.rod_calls / s->st.steps, (double)s->st.newton_iters / s->st.steps);
        free(j.th);
        lce_split_free(s);
    }
    ck_assert_double_le(rms[1], 0.2 * rms[0]);    /* measured 0.12 */
    ck_assert_double_le(rms[2], 0.05 * rms[0]);   /* measured 0.024 */
}
END_TEST

static Suite *ga_suite(void)
{
    Suite *s = suite_create("galpha");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_ga_coefficients);
    tcase_add_test(tc, test_ga_mode1_decay);
    tcase_add_test(tc, test_ga_order);
    tcase_add_test(tc, test_ga_oscill_jitter);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(ga_suite());
}
