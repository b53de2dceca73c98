/* test_heat.c -- eq. (3) with Robin faces (12)-(13): steady profile, energy balance,
 * observed orders in dt and dz, monotonicity in the stiff switching case, lumped vs CN. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "heat.h"
#include "linalg.h"
#include "photochem.h"
#include "split.h"
#include "util_check.h"

static lce_params base(int n_z, lce_heat_model m)
{
    lce_params p;
    lce_params_defaults(&p);
    p.n_z = n_z;
    p.heat_model = m;
    return p;
}

/* test_pulsed_substeps: measured 5.03e-4 */
#define TOL_PULSED 6e-4

static double order(double e1, double e2) { return log(e1 / e2) / log(2.0); }

/* Exact layer average of a top-lit Beer-Lambert source H0 exp(-(h/2 - z)/d). */
static void exp_source(const lce_params *p, double H0, double *H)
{
    double dz = p->h / p->n_z;
    for (int j = 0; j < p->n_z; j++) {
        double x1 = (p->h - (j + 1) * dz) / p->d, x2 = (p->h - j * dz) / p->d;
        H[j] = H0 * p->d * (exp(-x2) - exp(-x1)) / -dz;
    }
}

START_TEST(test_steady_uniform)
{
    /* -k T'' = H, Robin faces: T = T_env + H h/(2 h_c) + H/(2k) (h^2/4 - z^2).  The face
     * flux G_b (theta_b + H dz^2/(6k)) is exact for this quadratic, so the cell averages
     * are exact: round-off (asked: 1e-8 relative). */
    const int nzs[4] = {1, 3, 16, 64};
    for (int a = 0; a < 4; a++) {
        lce_params p = base(nzs[a], LCE_HEAT_CN);
        int n_z = p.n_z;
        lce_heat *ht = lce_heat_alloc(&p, 2, NULL);
        ck_assert_ptr_nonnull(ht);
        double H[128], H0 = 5e7, h = p.h, dz = h / n_z, k = p.k_a;
        for (int j = 0; j < 2 * n_z; j++) H[j] = H0;
        for (int n = 0; n < 40; n++) {
            ck_assert_int_eq(lce_heat_step(ht, 100.0, H, NULL, 1), LCE_OK);
            lce_heat_accept(ht);
        }
        double emax = 0.0, th_s = H0 * h / (2 * p.h_c);
        for (int j = 0; j < n_z; j++) {
            double z1 = -h / 2 + j * dz, z2 = z1 + dz;
            double ex = th_s + H0 / (2 * k) * (h * h / 4 - (z2 * z2 * z2 - z1 * z1 * z1) / (3 * dz));
            emax = fmax(emax, fabs(ht->T[j] - p.T_env - ex) / ex);
            emax = fmax(emax, fabs(ht->T[n_z + j] - p.T_env - ex) / ex);
        }
        /* round-off amplified by cond(K) ~ 2 k h/(h_c dz^2) = 4e5 at n_z = 16 */
        ck_assert_msg(emax <= 1e-10, "n_z %d: steady rel err %g", n_z, emax);
        if (n_z == 16) fprintf(stderr, "heat steady uniform source, n_z = 16: rel err %.3g\n", emax);
        lce_heat_free(ht);
    }
}
END_TEST

START_TEST(test_energy_balance)
{
    /* rho c_s sum_j (T - T_n)_j dz = dt sum_j H_j dz - loss, step by step, with CN steps,
     * restart steps, two dt, a non-uniform time-varying source; lumped too. */
    for (int model = 1; model <= 2; model++) {
        lce_params p = base(16, (lce_heat_model)model);
        const int n_cs = 3, n_z = 16;
        lce_heat *ht = lce_heat_alloc(&p, n_cs, NULL);
        double H[48], dz = p.h / n_z, worst = 0.0;
        for (int n = 0; n < 200; n++) {
            double dt = (n % 3 == 0) ? 0.01 : 0.004;
            for (int i = 0; i < n_cs; i++) {
                exp_source(&p, 5e7 * (1 + i) * (n % 20 < 10), H + i * n_z);
                H[i * n_z + 3] += 1e6 * sin(0.1 * n);
            }
            ck_assert_int_eq(lce_heat_step(ht, dt, H, NULL, n % 10 == 0), LCE_OK);
            for (int i = 0; i < n_cs; i++) {
                double stored = 0.0, gen = 0.0;
                for (int j = 0; j < n_z; j++) {
                    stored += p.rho * p.c_s * (ht->T[i * n_z + j] - ht->T_n[i * n_z + j]) * dz;
                    gen += dt * H[i * n_z + j] * dz;
                }
                /* in units of the heat content rho c_s h T_env: T is stored absolute, so
                 * T - T_n carries ~ n_z ulps of T */
                double scale = p.rho * p.c_s * p.h * p.T_env;
                worst = fmax(worst, fabs(stored - (gen - ht->loss[i])) / scale);
            }
            lce_heat_accept(ht);
        }
        fprintf(stderr, "heat energy balance (%s): worst %.3g of rho c h T_env\n",
                model == 1 ? "CN" : "lumped", worst);
        ck_assert_msg(worst <= 1e-14, "model %d: energy balance rel %g", model, worst);
        ck_assert(ht->T[n_z - 1] > p.T_env);
        lce_heat_free(ht);
    }
}
END_TEST

/* Smooth transient: source exp-profile * (1 - cos(w t)), T = T_env at t = 0 (f(0) = f'(0)
 * = 0, no discontinuity).  The source passed is the exact time average over the step. */
static void transient(const lce_params *p, double t_end, int N, double *Tout)
{
    const int n_z = p->n_z;
    lce_heat *ht = lce_heat_alloc(p, 1, NULL);
    ck_assert_ptr_nonnull(ht);
    for (int j = 0; j < n_z; j++) ht->T_n[j] = p->T_env;
    double *H = malloc((size_t)n_z * sizeof *H), *S = malloc((size_t)n_z * sizeof *S);
    exp_source(p, 5e7, S);
    double dt = t_end / N, w = 2 * 3.14159265358979323846 / t_end;
    for (int n = 0; n < N; n++) {
        double t0 = n * dt, t1 = t0 + dt;
        double f = 1.0 - (sin(w * t1) - sin(w * t0)) / (w * dt);
        for (int j = 0; j < n_z; j++) H[j] = S[j] * f;
        ck_assert_int_eq(lce_heat_step(ht, dt, H, NULL, 0), LCE_OK);
        lce_heat_accept(ht);
    }
    memcpy(Tout, ht->T, (size_t)n_z * sizeof *Tout);
    free(H);
    free(S);
    lce_heat_free(ht);
}

START_TEST(test_order_dt)
{
    lce_params p = base(16, LCE_HEAT_CN);
    p.h_c = 5e3;  /* strong cooling: the slow mode is resolved too (tau_m ~ 2e-3 s) */
    double t_end = 4e-3, ref[16], T[16], e[4];
    transient(&p, t_end, 8192, ref);
    for (int r = 0; r < 4; r++) {
        transient(&p, t_end, 8 << r, T);
        e[r] = 0.0;
        for (int j = 0; j < 16; j++) e[r] = fmax(e[r], fabs(T[j] - ref[j]));
    }
    fprintf(stderr, "heat CN dt order: err dt = t/8/2^r: %.3g %.3g %.3g %.3g (orders %.2f %.2f %.2f)\n",
            e[0], e[1], e[2], e[3], order(e[0], e[1]), order(e[1], e[2]), order(e[2], e[3]));
    for (int r = 0; r < 3; r++)
        ck_assert_msg(order(e[r], e[r + 1]) >= 1.9, "dt order %.3f", order(e[r], e[r + 1]));
}
END_TEST

START_TEST(test_order_dz)
{
    /* Same transient, same dt (time error common to all), n_z = 8..64 against n_z = 512
     * averaged onto the coarse layers. */
    lce_params p = base(512, LCE_HEAT_CN);
    p.h_c = 5e3;
    double t_end = 2e-3, e[4];
    int N = 400;
    double *ref = malloc(512 * sizeof *ref), T[64];
    transient(&p, t_end, N, ref);
    for (int r = 0; r < 4; r++) {
        int n_z = 8 << r, f = 512 / n_z;
        p.n_z = n_z;
        transient(&p, t_end, N, T);
        e[r] = 0.0;
        for (int j = 0; j < n_z; j++) {
            double avg = 0.0;
            for (int q = 0; q < f; q++) avg += ref[j * f + q] / f;
            e[r] = fmax(e[r], fabs(T[j] - avg));
        }
    }
    fprintf(stderr, "heat dz order: err n_z = 8..64: %.3g %.3g %.3g %.3g (orders %.2f %.2f %.2f)\n",
            e[0], e[1], e[2], e[3], order(e[0], e[1]), order(e[1], e[2]), order(e[2], e[3]));
    for (int r = 0; r < 3; r++)
        ck_assert_msg(order(e[r], e[r + 1]) >= 1.9, "dz order %.3f", order(e[r], e[r + 1]));
    free(ref);
}
END_TEST

/* The hard case: dt = 1000 x the thickness diffusion time, light toggling every step,
 * from T_env with heating only. */
static void hard_case(double h_c, int restart_every_step, double *Tmin_rel, double *over,
                      int *max_grew, double *ring)
{
    lce_params p = base(16, LCE_HEAT_CN);
    p.h_c = h_c;
    const int n_z = 16;
    double t_diff = p.rho * p.c_s * p.h * p.h / p.k_a, dt = 1000 * t_diff;
    double Hon[16], zero[16] = {0};
    exp_source(&p, 5e7, Hon);
    /* discrete steady state under the source always on (BE to convergence) */
    lce_heat *ss = lce_heat_alloc(&p, 1, NULL);
    for (int n = 0; n < 200; n++) {
        lce_heat_step(ss, 100 * dt, Hon, NULL, 1);
        lce_heat_accept(ss);
    }
    lce_heat *ht = lce_heat_alloc(&p, 1, NULL);
    ht->T_n[0] = p.T_env;
    for (int j = 0; j < n_z; j++) ht->T_n[j] = p.T_env;
    *Tmin_rel = INFINITY;
    *over = -INFINITY;
    *max_grew = 0;
    double spread_on = 0.0, spread_off = 0.0;
    for (int n = 0; n < 300; n++) {
        int on = n % 2 == 0;
        double mx0 = -INFINITY, mx1 = -INFINITY;
        for (int j = 0; j < n_z; j++) mx0 = fmax(mx0, ht->T_n[j]);
        ck_assert_int_eq(lce_heat_step(ht, dt, on ? Hon : zero, NULL, restart_every_step || n == 0), LCE_OK);
        for (int j = 0; j < n_z; j++) {
            *Tmin_rel = fmin(*Tmin_rel, ht->T[j] - p.T_env);
            *over = fmax(*over, ht->T[j] - ss->T[j]);
            mx1 = fmax(mx1, ht->T[j]);
        }
        if (!on && mx1 > mx0) *max_grew = 1;
        /* after 1000 diffusion times without a source the exact profile is uniform (to
         * e^{-1000 pi^2}); ringing shows up as the last on-step profile, flipped */
        double spread = ht->T[n_z - 1] - ht->T[0];
        if (on) spread_on = fmax(spread_on, fabs(spread));
        else spread_off = fmax(spread_off, fabs(spread));
        lce_heat_accept(ht);
    }
    *ring = spread_off / spread_on;
    lce_heat_free(ht);
    lce_heat_free(ss);
}

START_TEST(test_monotone_hard_case)
{
    /* Proven for the restart path (heat.c): T >= T_env exactly, T <= steady state of the
     * always-on source, and with the light off max T never grows.  No ringing: after an
     * off step the through-thickness spread is < 1e-6 of the on-step spread. */
    const double hcs[3] = {25.0, 5.0, 0.5};
    for (int c = 0; c < 3; c++) {
        double tmin, over, ring;
        int grew;
        hard_case(hcs[c], 1, &tmin, &over, &grew, &ring);
        ck_assert_msg(tmin >= 0.0, "h_c %g: T - T_env min %g", hcs[c], tmin);
        ck_assert_msg(over <= 1e-9, "h_c %g: overshoot %g K", hcs[c], over);
        ck_assert(!grew);
        ck_assert_msg(ring <= 1e-6, "h_c %g: ringing ratio %g", hcs[c], ring);
        if (c == 0)
            fprintf(stderr, "hard case (restart each step, h_c = 25): min T - T_env %.3g K, "
                    "T - T_ss max %.3g K, ringing %.2g\n", tmin, over, ring);
    }
    /* Plain CN (restart only on the first step; h_c = 0.5 so that dt < rho c h/G_b keeps
     * CN on) rings: the off-step profile is the on-step one flipped.  Not vacuous. */
    double tmin, over, ring;
    int grew;
    hard_case(0.5, 0, &tmin, &over, &grew, &ring);
    fprintf(stderr, "plain CN, h_c = 0.5, dt = 1000 t_diff: ringing ratio %.3g\n", ring);
    ck_assert(ring > 0.5);
}
END_TEST

/* ---- TWO-SCALE (heat_model = lumped; auto away from source jumps) ------------------ */

START_TEST(test_two_scale_uniform_source_exact)
{
    /* Uniform source H0 from a uniform start: the quasi-steady profile is the parabola
     * (H0 - a)/(2k) (h^2/12 - z^2) about the mean, and the mean obeys
     *   rho c dtheta_m/dt = H0 - (2 h_c/h) theta_m/(1 + Bi/6)
     * (the face sits (H0 - a) h^2/(12 k) below the mean).  The finite volumes are exact
     * for this quadratic, so cell averages and mean agree with it to round-off, for any
     * dt, on every n_z (n_z = 1: the mean alone). */
    const int nzs[4] = {1, 3, 16, 64};
    double worst_m = 0.0, worst_p = 0.0;
    for (int a = 0; a < 4; a++) {
        lce_params p = base(nzs[a], LCE_HEAT_LUMPED);
        p.h_c = 500.0;                         /* Bi = 0.025: the correction is visible */
        const int n_z = p.n_z;
        lce_heat *ht = lce_heat_alloc(&p, 1, NULL);
        ck_assert_ptr_nonnull(ht);
        double H[64], H0 = 5e7, h = p.h, k = p.k_a, dz = h / n_z, rc = p.rho * p.c_s;
        double Bi = p.h_c * h / k, th0 = 3.0, t = 0.0;
        for (int j = 0; j < n_z; j++) { H[j] = H0; ht->T_n[j] = p.T_env + th0; }
        const double lam = 2 * p.h_c / (rc * h * (1 + Bi / 6)), thinf = H0 * h * (1 + Bi / 6) / (2 * p.h_c);
        const double dts[3] = {1e-4, 0.01, 0.3};
        for (int n = 0; n < 3; n++) {
            ck_assert_int_eq(lce_heat_step(ht, dts[n], H, NULL, n == 0), LCE_OK);
            ck_assert_int_eq(ht->qs_step, 1);
            lce_heat_accept(ht);
            t += dts[n];
            double thm = thinf + (th0 - thinf) * exp(-lam * t), mean = 0.0;
            for (int j = 0; j < n_z; j++) mean += (ht->T[j] - p.T_env) / n_z;
            worst_m = fmax(worst_m, fabs(mean - thm) / thm);
            double am = H0 - 2 * p.h_c / h * thm / (1 + Bi / 6);   /* rho c dtheta_m/dt */
            for (int j = 0; j < n_z; j++) {
                double z1 = -h / 2 + j * dz, z2 = z1 + dz;
                double par = (H0 - am) / (2 * k) * (h * h / 12 - (z2 * z2 * z2 - z1 * z1 * z1) / (3 * dz));
                double spread = (H0 - am) * h * h / (8 * k);
                worst_p = fmax(worst_p, fabs(ht->T[j] - p.T_env - thm - par) / spread);
            }
        }
        lce_heat_free(ht);
    }
    fprintf(stderr, "two-scale, uniform source, Bi = 0.025: mean vs exact ODE %.3g (relative), "
            "profile vs parabola %.3g of its spread\n", worst_m, worst_p);
    ck_assert_double_le(worst_m, 1e-12);
    ck_assert_double_le(worst_p, 1e-8);
}
END_TEST

START_TEST(test_two_scale_steady_is_cn_steady)
{
    /* Constant non-uniform source (top-lit exponential, and a source from below): after
     * many slow times both methods sit at K^{-1} b(H), the same discrete steady state. */
    const int nzs[3] = {2, 6, 32};
    double worst = 0.0;
    for (int a = 0; a < 3; a++) {
        lce_params pl = base(nzs[a], LCE_HEAT_LUMPED), pc = base(nzs[a], LCE_HEAT_CN);
        const int n_z = pl.n_z;
        lce_heat *hl = lce_heat_alloc(&pl, 2, NULL), *hc = lce_heat_alloc(&pc, 2, NULL);
        double H[64];
        exp_source(&pl, 5e7, H);
        for (int j = 0; j < n_z; j++) H[n_z + j] = 0.3 * H[n_z - 1 - j] + 1e6;
        for (int n = 0; n < 60; n++) {
            ck_assert_int_eq(lce_heat_step(hl, 10.0, H, NULL, n == 0), LCE_OK);
            ck_assert_int_eq(lce_heat_step(hc, 10.0, H, NULL, 1), LCE_OK);
            lce_heat_accept(hl);
            lce_heat_accept(hc);
        }
        for (int i = 0; i < 2; i++) {
            double spread = fabs(hc->T[i * n_z + n_z - 1] - hc->T[i * n_z]), rise = hc->T[i * n_z] - pc.T_env;
            for (int j = 0; j < n_z; j++) {
                double d = fabs(hl->T[i * n_z + j] - hc->T[i * n_z + j]);
                worst = fmax(worst, d / rise);
                if (n_z > 2) ck_assert_double_le(d, 1e-6 * spread);
            }
        }
        lce_heat_free(hl);
        lce_heat_free(hc);
    }
    fprintf(stderr, "two-scale vs CN steady state: %.3g of the rise\n", worst);
    ck_assert_double_le(worst, 1e-11);   /* round-off amplified by cond(K) ~ 1e5 at n_z = 32 */
}
END_TEST

/* Photochemistry and heat over the bend/photostress light (top lit, J = 400, bleaching):
 * heat model `m` at dt = 0.05 against CN with dt/500 (resolves t_diff = 1e-3 s); errors
 * of the temperature and of the thermal spontaneous curvature (eq. 11) it produces. */
typedef struct { double rise, dT_spread, kap_rel, kap_max, mean_rel, kap_cn, mean_cn; } vs_cn;

static vs_cn against_fine_cn(lce_heat_model m, double h_c, int pulsed)
{
    lce_params p = base(16, m);
    p.h_c = h_c;
    lce_params pc = p, pth = p;
    pc.heat_model = LCE_HEAT_CN;
    pth.effects = LCE_FX_THERMAL;
    lce_heat *hl = lce_heat_alloc(&p, 1, NULL), *hc = lce_heat_alloc(&pc, 1, NULL), *h2 = lce_heat_alloc(&pc, 1, NULL);
    lce_photo *ph = lce_photo_alloc(&p, 1, NULL);
    ck_assert(hl && hc && h2 && ph);
    const double dt = 0.05;
    const int sub = 500;
    vs_cn r = {0, 0, 0, 0, 0, 0, 0};
    int was_on = 0;
    for (int n = 0; n < 600; n++) {
        int on = !pulsed || fmod(n * dt + 0.5 * dt, 1.2) < 0.2;
        double J = on ? 400.0 : 0.0;
        signed char f = 1;
        int jump = on != was_on || n == 0;
        /* the source at the end of each substep from the exact bleaching of the layers:
         * one photochemistry step per substep for the reference */
        lce_photo_step(ph, dt, &J, &f, &J, &f);
        ck_assert_int_eq(lce_heat_step(hl, dt, ph->H, ph->H1, jump), LCE_OK);
        ck_assert_int_eq(lce_heat_step(h2, dt, ph->H, NULL, jump), LCE_OK);   /* coarse CN */
        lce_photo *ps = lce_photo_alloc(&p, 1, NULL);
        memcpy(ps->nc0, ph->nc0, 16 * sizeof(double));
        for (int k = 0; k < sub; k++) {
            lce_photo_step(ps, dt / sub, &J, &f, &J, &f);
            lce_photo_accept(ps);
            ck_assert_int_eq(lce_heat_step(hc, dt / sub, ps->H, NULL, k == 0 && jump), LCE_OK);
            if (k < sub - 1) lce_heat_accept(hc);
        }
        lce_photo_free(ps);
        lce_photo_accept(ph);
        was_on = on;
        double ml = 0.0, mc = 0.0, m2 = 0.0;
        for (int j = 0; j < 16; j++) {
            r.rise = fmax(r.rise, hc->T[j] - p.T_env);
            ml += hl->T[j] / 16;
            mc += hc->T[j] / 16;
            m2 += h2->T[j] / 16;
        }
        r.dT_spread = fmax(r.dT_spread, fabs(hc->T[15] - hc->T[0]));
        r.mean_rel = fmax(r.mean_rel, fabs(ml - mc));
        r.mean_cn = fmax(r.mean_cn, fabs(m2 - mc));
        double eb, kl, kc, k2;
        lce_photo_strain(&pth, 1, 16, ph->nc, hl->T, &eb, &kl);
        lce_photo_strain(&pth, 1, 16, ph->nc, hc->T, &eb, &kc);
        lce_photo_strain(&pth, 1, 16, ph->nc, h2->T, &eb, &k2);
        r.kap_max = fmax(r.kap_max, fabs(kc));
        r.kap_rel = fmax(r.kap_rel, fabs(kl - kc));
        r.kap_cn = fmax(r.kap_cn, fabs(k2 - kc));
        lce_heat_accept(hl);
        lce_heat_accept(hc);
        lce_heat_accept(h2);
    }
    r.kap_rel /= r.kap_max;
    r.kap_cn /= r.kap_max;
    r.mean_rel /= r.rise;
    r.mean_cn /= r.rise;
    lce_photo_free(ph);
    lce_heat_free(hl);
    lce_heat_free(hc);
    lce_heat_free(h2);
    return r;
}

START_TEST(test_two_scale_keeps_the_thermal_curvature)
{
    /* The quasi-steady profile lags the source by t_diff/pi^2: thermal curvature within
     * a small factor of lag = t_diff Gamma J/pi^2 = 4.1e-5 of its largest value, steady
     * light in air and in water and the photostress pulses (auto: CN for 3 t_diff after
     * each switch).  The uniform model of before dropped all of it (relative error 1). */
    const double hcs[2] = {5.0, 25.0};
    for (int c = 0; c < 2; c++) {
        const int pulsed = c;       /* bend in air (steady), photostress in water */
        vs_cn r = against_fine_cn(LCE_HEAT_AUTO, hcs[c], pulsed);
        fprintf(stderr, "auto (two-scale) vs fine CN (h_c = %g, %s): rise %.4g K, spread %.3g K, "
                "thermal curvature error %.3g of max %.3g /m, mean %.3g of the rise; "
                "CN at the same dt: %.3g, %.3g\n",
                hcs[c], pulsed ? "pulses" : "steady", r.rise, r.dT_spread, r.kap_rel,
                r.kap_max, r.mean_rel, r.kap_cn, r.mean_cn);
        ck_assert(r.rise > 1.0);
        ck_assert_double_le(r.kap_rel, 1e-4);
        /* the mean: the step's own O(dt^2) time error (dt^2 Gamma J/(12 tau_m) of the
         * rise, tau_m = rho c h/(2 h_c): 8e-5 in water), as CN's at the same dt */
        ck_assert_double_le(r.mean_rel, 2e-4);
    }
}
END_TEST

START_TEST(test_auto_choice_and_factors)
{
    /* auto: TWO-SCALE where lag = t_diff Gamma J/pi^2 <= 1e-4, Bi <= 0.1, inertia off --
     * whatever the dt setting and the effects; per step only >= 3 t_diff after a jump */
    lce_params p = base(16, LCE_HEAT_AUTO);
    const double dts[3] = {0.05, 1e-3, 10.0};
    for (int e = 0; e < 3; e++)
        for (int d = 0; d < 3; d++) {
            p.effects = (lce_effects)e;
            p.dt = dts[d];
            lce_heat *ht = lce_heat_alloc(&p, 1, NULL);
            ck_assert_int_eq(ht->lumped, 1);
            ck_assert_double_eq_tol(ht->lag, 1.2e3 * 1666 * 1e-10 / 0.2 * 0.4 / 9.869604401089358, 1e-18);
            lce_heat_free(ht);
        }
    p = base(16, LCE_HEAT_AUTO);
    lce_params q = p;
    q.inertia = 1;                            /* the light changes at the vibration */
    lce_heat *ht = lce_heat_alloc(&q, 1, NULL);
    ck_assert_int_eq(ht->lumped, 0);
    lce_heat_free(ht);
    q = p;
    q.h = 20e-6;                              /* lag 1.6e-4 */
    ht = lce_heat_alloc(&q, 1, NULL);
    ck_assert_int_eq(ht->lumped, 0);
    lce_heat_free(ht);
    q = p;
    q.h_c = 0.11 * q.k_a / q.h;               /* Bi = 0.11 */
    ht = lce_heat_alloc(&q, 1, NULL);
    ck_assert_int_eq(ht->lumped, 0);
    lce_heat_free(ht);
    q = p;
    q.J = 8e4;  q.h_c = 5.0;                  /* lag 8e-3 */
    ht = lce_heat_alloc(&q, 1, NULL);
    ck_assert_int_eq(ht->lumped, 0);
    lce_heat_free(ht);
    /* forced two-scale where its bound fails: said (one warning each); auto: silent */
    lce_warnings w;
    q = p;
    q.h = 200e-6;
    q.heat_model = LCE_HEAT_LUMPED;
    ht = lce_heat_alloc(&q, 1, NULL);
    lce_warn_init(&w);
    lce_heat_warnings(ht, &w);
    ck_assert_int_eq(w.n, 1);
    ck_assert_ptr_nonnull(strstr(w.msg[0], "lags the source by t_diff Gamma J/pi^2 = 0.016"));
    lce_heat_free(ht);
    q.heat_model = LCE_HEAT_AUTO;
    ht = lce_heat_alloc(&q, 1, NULL);
    lce_warn_init(&w);
    lce_heat_warnings(ht, &w);
    ck_assert_int_eq(w.n, 0);
    ck_assert_int_eq(ht->lumped, 0);
    lce_heat_free(ht);
    /* per step: the steps taken decide; CN until 3 t_diff = 3e-3 s after a jump */
    ht = lce_heat_alloc(&p, 1, NULL);
    double Hs[16];
    exp_source(&p, 5e7, Hs);
    const double steps[6] = {5e-4, 1e-3, 1e-3, 1e-3, 2e-3, 2e-3};
    const int want[6] = {0, 0, 0, 1, 0, 1}, jump[6] = {1, 0, 0, 0, 1, 0};
    for (int n = 0; n < 6; n++) {
        for (int again = 0; again < 2; again++) {   /* a repeated call decides the same */
            ck_assert_int_eq(lce_heat_step(ht, steps[n], Hs, NULL, jump[n]), LCE_OK);
            ck_assert_msg(ht->qs_step == want[n], "step %d: qs %d", n, ht->qs_step);
        }
        lce_heat_accept(ht);
    }
    ck_assert_int_eq(ht->n_acc_qs, 2);
    ck_assert_int_eq(ht->n_acc_cn, 4);
    lce_heat_free(ht);
    /* alternating dt: two factorizations in all; several cross-sections in one call give
     * the same as one at a time */
    p = base(16, LCE_HEAT_CN);
    const int n_cs = 4;
    lce_heat *all = lce_heat_alloc(&p, n_cs, NULL);
    lce_heat *one[4];
    double H[64];
    for (int i = 0; i < n_cs; i++) {
        one[i] = lce_heat_alloc(&p, 1, NULL);
        exp_source(&p, 1e7 * (i + 1), H + 16 * i);
    }
    for (int n = 0; n < 20; n++) {
        double dt = (n % 2) ? 0.05 : 0.013;
        ck_assert_int_eq(lce_heat_step(all, dt, H, NULL, n == 0), LCE_OK);
        lce_heat_accept(all);
        for (int i = 0; i < n_cs; i++) {
            lce_heat_step(one[i], dt, H + 16 * i, NULL, n == 0);
            lce_heat_accept(one[i]);
        }
    }
    ck_assert_int_eq(all->n_factor, 2);
    for (int i = 0; i < n_cs; i++) {
        for (int j = 0; j < 16; j++) ck_assert_double_eq_tol(all->T[16 * i + j], one[i]->T[j], 1e-12);
        lce_heat_free(one[i]);
    }
    /* mirror: the source from below gives the mirrored profile */
    double Hm[32], Tm[32];
    exp_source(&p, 5e7, Hm);
    for (int j = 0; j < 16; j++) Hm[16 + j] = Hm[15 - j];
    lce_heat *mm = lce_heat_alloc(&p, 2, NULL);
    for (int n = 0; n < 30; n++) {
        lce_heat_step(mm, 0.02, Hm, NULL, n == 0);
        lce_heat_accept(mm);
    }
    memcpy(Tm, mm->T, sizeof Tm);
    for (int j = 0; j < 16; j++) ck_assert_double_eq_tol(Tm[j], Tm[31 - j], 1e-11);
    ck_assert(Tm[15] > Tm[0]);
    lce_heat_free(mm);
    /* errors */
    double bad[64];
    for (int j = 0; j < 64; j++) bad[j] = NAN;
    ck_assert_int_eq(lce_heat_step(all, 0.05, bad, NULL, 0), LCE_ENAN);
    ck_assert_int_eq(lce_heat_step(all, 0.0, H, NULL, 0), LCE_EARG);
    ck_assert_ptr_null(lce_heat_alloc(&p, 0, NULL));
    lce_heat_free(all);
    lce_heat_free(NULL);
}
END_TEST

static double anti_moment(double h, double d, double z)
{
    double P = z * z * z / 6 - h * h * z / 8, P1 = z * z / 2 - h * h / 8, P2 = z, P3 = 1.0;
    return exp((z - 0.5 * h) / d) * d * (P - d * P1 + d * d * P2 - d * d * d * P3);
}

START_TEST(test_nz_thermal_warning)
{
    /* the thermal curvature's n_z error: kappa_th0 by Simpson against the closed form of
     * 12 C_th/(k h^3) |int (z^3/6 - h^2 z/8) zeta J e^{(z - h/2)/d} dz|; quiet at the
     * defaults (2.9e-6 L at n_z = 6, measured 2.9e-6 in the coupled bend), said at J = 4e4 */
    lce_params p = base(6, LCE_HEAT_AUTO);
    p.h_c = 5.0;
    const double h = p.h, d = p.d, a = h / d;
    /* int_{-h/2}^{h/2} P(z) e^{(z - h/2)/d} dz, P = z^3/6 - h^2 z/8, in closed form:
     * the antiderivative e^{(z - h/2)/d} d (P - d P' + d^2 P'' - d^3 P''') */
    const double I = anti_moment(h, d, 0.5 * h) - anti_moment(h, d, -0.5 * h);
    double k0 = 12 * p.C_th / (p.k_a * h * h * h) * fabs(p.zeta * p.J * I);
    double want = 0.83 * (1 + 0.15 * a / 6) / 36 * k0 * 0.5 * p.L;
    fprintf(stderr, "thermal curvature scale %.6g /m, n_z = 6 tip error model %.3e L (%.3e)\n", k0,
            want, lce_heat_nz_tip_error(&p, 6));
    ck_assert_double_eq_tol(lce_heat_nz_tip_error(&p, 6), want, 1e-6 * want);
    lce_heat *ht = lce_heat_alloc(&p, 1, NULL);
    lce_warnings w;
    lce_warn_init(&w);
    lce_heat_warnings(ht, &w);
    ck_assert_int_eq(w.n, 0);
    lce_heat_free(ht);
    p.J = 4e4;
    p.n_z = 4;
    ht = lce_heat_alloc(&p, 1, NULL);
    lce_warn_init(&w);
    lce_heat_warnings(ht, &w);
    ck_assert_int_eq(w.n, 1);
    ck_assert_ptr_nonnull(strstr(w.msg[0], "n_z = 4 is coarse for the thermal spontaneous curvature"));
    ck_assert_ptr_nonnull(strstr(w.msg[0], "set n_z >= 15"));
    lce_heat_free(ht);
    p.effects = LCE_FX_CHEMICAL;
    ck_assert_double_eq(lce_heat_nz_tip_error(&p, 4), 0.0);
}
END_TEST

/* Pulsed source across switches against the exact solution of the semi-discrete system
 * rho c_s theta' = -K theta + bw H (heat.h lce_heat_operator; modes of K, dsygv): photostress'
 * slab (h = 10 um, h_c = 25, n_z = 4), the source on for 0.2 s, off for 1 s, twice; fixed
 * steps dt landing on every switch, restart after each.  The error of the layer mean
 * (the slow mode: it sets the thermal stress), max over the steps relative to its largest
 * value, into *em; of the profile (relative to max theta) into *ep; T at the end. */
static void pulsed(double dt, double x_sub, double *em, double *ep, double *Tend)
{
    lce_params p = base(4, LCE_HEAT_CN);
    p.h = 10e-6;
    p.k_a = 0.2;
    p.rho = 1200;
    p.c_s = 1666;
    p.h_c = 25;
    p.d = 8e-6;
    const int n = 4;
    const double rc = p.rho * p.c_s;
    double d[4], e[3], bw[4], K[16] = {0}, M[16] = {0}, w[4], S[4], q[4], g[4], th[4];
    lce_heat_operator(&p, n, d, e, bw);
    for (int j = 0; j < n; j++) {
        K[j * n + j] = d[j];
        if (j < n - 1) K[j * n + j + 1] = K[(j + 1) * n + j] = e[j];
        M[j * n + j] = 1.0;
    }
    lce_dense *dn = lce_dense_alloc(n);
    ck_assert_int_eq(lce_dense_sygv(dn, n, K, M, w), 0);   /* K: the modes, column-major */
    lce_dense_free(dn);
    exp_source(&p, 5e7, S);
    lce_heat *ht = lce_heat_alloc(&p, 1, NULL);
    ck_assert_ptr_nonnull(ht);
    lce_heat_set_substep(ht, x_sub);
    for (int k = 0; k < n; k++) q[k] = 0.0;
    const double sw[4] = {0.2, 1.2, 1.4, 2.4};
    double t = 0.0, mmax = 0.0, tmax = 0.0, dm = 0.0, dp = 0.0, H[4];
    for (int s = 0; s < 4; s++) {
        const int on = s % 2 == 0, N = (int)lround((sw[s] - t) / dt);
        for (int j = 0; j < n; j++) H[j] = on ? S[j] : 0.0;
        for (int k = 0; k < n; k++) {   /* g = V^T bw H / (rho c_s) */
            g[k] = 0.0;
            for (int j = 0; j < n; j++) g[k] += K[k * n + j] * bw[j] * H[j] / rc;
        }
        for (int i = 0; i < N; i++) {
            ck_assert_int_eq(lce_heat_step(ht, dt, H, NULL, i == 0), LCE_OK);
            lce_heat_accept(ht);
            double me = 0.0, mn = 0.0;
            for (int k = 0; k < n; k++) {   /* exact over the step: constant source */
                const double l = w[k] / rc, a = expm1(-l * dt);
                q[k] = q[k] * (1.0 + a) - a / l * g[k];
            }
            for (int j = 0; j < n; j++) {
                th[j] = 0.0;
                for (int k = 0; k < n; k++) th[j] += K[k * n + j] * q[k];
                me += th[j] / n;
                mn += (ht->T[j] - p.T_env) / n;
                tmax = fmax(tmax, fabs(th[j]));
                dp = fmax(dp, fabs(ht->T[j] - p.T_env - th[j]));
            }
            mmax = fmax(mmax, fabs(me));
            dm = fmax(dm, fabs(mn - me));
        }
        t = sw[s];
    }
    memcpy(Tend, ht->T, sizeof H);
    lce_heat_free(ht);
    *em = dm / mmax;
    *ep = dp / tmax;
}

START_TEST(test_pulsed_substeps)
{
    /* Without substeps CN (BE-started after each switch, heat.c) is second order on the
     * slow mode (x = dt 2 G_b/(rho c_s h) = 0.125 at dt = 0.05; measured orders 1.88, 1.94,
     * 1.97: asked >= 1.85); with the split's x_sub (tol = 1e-4: 0.032) dt = 0.05 takes 4
     * substeps, exactly the run at dt = 0.0125 (mean error 5.03e-4, without 8.07e-3). */
    const double dts[4] = {0.05, 0.025, 0.0125, 0.00625};
    double em[4], ep[4], es, eps, T[4][4], Ts[4];
    for (int r = 0; r < 4; r++) pulsed(dts[r], 0.0, &em[r], &ep[r], T[r]);
    lce_params p;
    lce_params_defaults(&p);
    p.tol = 1e-4;
    const double xs = lce_split_heat_xsub(&p);
    pulsed(0.05, xs, &es, &eps, Ts);
    fprintf(stderr, "heat pulsed vs exact, mean: dt 0.05..0.00625 %.3g %.3g %.3g %.3g (orders %.2f %.2f "
                    "%.2f), profile %.3g .. %.3g; x_sub %.3g at dt 0.05: mean %.3g, profile %.3g\n",
            em[0], em[1], em[2], em[3], order(em[0], em[1]), order(em[1], em[2]), order(em[2], em[3]),
            ep[0], ep[3], xs, es, eps);
    for (int r = 0; r < 3; r++)
        ck_assert_msg(order(em[r], em[r + 1]) >= 1.85, "order %.3f", order(em[r], em[r + 1]));
    for (int j = 0; j < 4; j++)   /* the same operations in the same order */
        ck_assert_msg(Ts[j] == T[2][j], "x_sub: T %.17g, the dt/4 run %.17g", Ts[j], T[2][j]);
    ck_assert_msg(es <= TOL_PULSED, "x_sub: mean error %g", es);
}
END_TEST

static Suite *heat_suite(void)
{
    Suite *s = suite_create("heat");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, test_steady_uniform);
    tcase_add_test(tc, test_energy_balance);
    tcase_add_test(tc, test_order_dt);
    tcase_add_test(tc, test_order_dz);
    tcase_add_test(tc, test_monotone_hard_case);
    tcase_add_test(tc, test_two_scale_uniform_source_exact);
    tcase_add_test(tc, test_two_scale_steady_is_cn_steady);
    tcase_add_test(tc, test_two_scale_keeps_the_thermal_curvature);
    tcase_add_test(tc, test_auto_choice_and_factors);
    tcase_add_test(tc, test_nz_thermal_warning);
    tcase_add_test(tc, test_pulsed_substeps);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(heat_suite());
}
