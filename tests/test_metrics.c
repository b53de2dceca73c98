/* test_metrics.c -- the oscillation metrics on synthetic signals with known answers:
 * a steady sine (frequency, amplitude, mean, cycles), growing and decaying ones (growth
 * rate, last cycle's amplitude), noise, a constant, too few cycles, the energy ledger
 * (limit cycle against free vibration), and the observed order of the frequency and
 * amplitude errors against the samples per period. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "lce_error.h"
#include "metrics.h"
#include "util_check.h"

#define NMAX 200000
static double T[NMAX], Y[NMAX], WL[NMAX], WD[NMAX], EK[NMAX];

#define M_PI 3.14159265358979323846
static const double L = 5e-3, F = 18.7, A = 1e-3, M = -2e-3;

/* y = M + A e^{sig t} sin(2 pi F t + phi) at n samples t = t0 + i dt. */
static int sample(double t0, double dt, int n, double sig, double phi)
{
    for (int i = 0; i < n; i++) {
        T[i] = t0 + i * dt;
        Y[i] = M + A * exp(sig * T[i]) * sin(2 * M_PI * F * T[i] + phi);
    }
    return n;
}

/* Exact half peak-to-peak of A e^{sig t} sin(2 pi F t + phi) over [a, b] (dense). */
static double exact_half_range(double a, double b, double sig, double phi)
{
    double mx = -INFINITY, mn = INFINITY;
    for (int k = 0; k <= 200000; k++) {
        double t = a + (b - a) * k / 200000.0;
        double v = A * exp(sig * t) * sin(2 * M_PI * F * t + phi);
        mx = fmax(mx, v);
        mn = fmin(mn, v);
    }
    return 0.5 * (mx - mn);
}

START_TEST(steady_sine)
{
    /* 2 s at dt = 1e-3 (53.5 samples per period), starting at a minimum (phi = -pi/2):
     * upward crossings of M at (k + 1/4)/F, k = 0..37 inside (37.25/F = 1.992 s, the next
     * at 2.045 s): K = 37 full cycles. */
    int n = sample(0.0, 1e-3, 2001, 0.0, -M_PI / 2);
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    fprintf(stderr, "steady sine: K %d  f err %.3e  amp err %.3e  mean err %.3e  growth %.3e/s  cv %.3e\n",
            r.cycles, r.freq_Hz / F - 1, r.amp_m / A - 1, (r.mean_m - M) / A, r.growth_per_s, r.period_cv);
    ck_assert_int_eq(r.cycles, 37);
    ck_assert_str_eq(lce_osc_state_name(r.state), "free_vibration");
    ck_assert_double_eq_tol(r.freq_Hz / F, 1.0, 1e-9);
    ck_assert_double_eq_tol(r.amp_m / A, 1.0, 5e-6);
    ck_assert_double_eq_tol((r.mean_m - M) / A, 0.0, 2e-8);
    ck_assert_double_eq_tol(r.growth_per_s, 0.0, 1e-7);
    ck_assert(r.period_cv < 1e-7);
    ck_assert(isnan(r.W_light_cycle) && isnan(r.W_diss_cycle) && isnan(r.E_cycle));
    /* with physical dissipation in the model, a constant envelope is sustained by the
     * light: a limit cycle */
    o.dissipative = 1;
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_LIMIT_CYCLE);
}
END_TEST

/* Growing (sig > 0) and decaying (sig < 0): growth rate, state, last cycle. */
static void check_envelope(double sig, lce_osc_state want)
{
    int n = sample(0.0, 1e-3, 2001, sig, -M_PI / 2);
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    /* the last full cycle lies between the true crossings 36 and 37 of the center */
    double a = (36 + 0.25) / F, b = (37 + 0.25) / F;
    double amp = exact_half_range(a, b, sig, -M_PI / 2);
    fprintf(stderr, "sig %+.2f: %s K %d  growth err %.3e  f err %.3e  last amp err %.3e\n", sig,
            lce_osc_state_name(r.state), r.cycles, r.growth_per_s / sig - 1, r.freq_Hz / F - 1,
            r.amp_m / amp - 1);
    ck_assert_int_eq(r.state, want);
    ck_assert_int_eq(r.cycles, 37);
    ck_assert_double_eq_tol(r.growth_per_s / sig, 1.0, 1e-4);
    ck_assert_double_eq_tol(r.growth_per_cycle, sig / F, 1e-4 * fabs(sig) / F);
    /* crossings of the whole-cycle mean, which is not the center of a growing or
     * decaying sine: a frequency bias of about (sig/omega)^2 = 1.8e-5 (either sign of
     * sig), documented in metrics.h */
    ck_assert_double_eq_tol(r.freq_Hz / F, 1.0, 3e-5);
    ck_assert_double_eq_tol(r.amp_m / amp, 1.0, 1e-5);
}

START_TEST(growing_sine) { check_envelope(0.5, LCE_OSC_GROWING); }
END_TEST

START_TEST(decaying_sine) { check_envelope(-0.5, LCE_OSC_DECAYING); }
END_TEST

START_TEST(envelope_threshold)
{
    /* growth per cycle just inside / outside envelope_tol: sig = +-0.9 and +-1.1 times
     * envelope_tol F */
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    const double s[4] = {0.9, -0.9, 1.1, -1.1};
    const lce_osc_state want[4] = {LCE_OSC_FREE_VIBRATION, LCE_OSC_FREE_VIBRATION, LCE_OSC_GROWING,
                                   LCE_OSC_DECAYING};
    for (int k = 0; k < 4; k++) {
        int n = sample(0.0, 1e-3, 2001, s[k] * o.envelope_tol * F, -M_PI / 2);
        ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
        ck_assert_msg(r.state == want[k], "%g x tol: %s", s[k], lce_osc_state_name(r.state));
    }
}
END_TEST

static unsigned long lcg = 12345;
static double unif(void) /* in [-1, 1) */
{
    lcg = lcg * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(lcg >> 11) / 4503599627370496.0 - 1.0;
}

START_TEST(noise)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    int n = 2001;
    /* white noise of 0.1 mm: moving, no period */
    for (int i = 0; i < n; i++) { T[i] = 1e-3 * i; Y[i] = M + 1e-4 * unif(); }
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    fprintf(stderr, "noise: %s K %d cv %.3f (f %.1f Hz)\n", lce_osc_state_name(r.state), r.cycles,
            r.period_cv, r.freq_Hz);
    ck_assert_int_eq(r.state, LCE_OSC_APERIODIC);
    /* round-off-size noise around a rest position: static, no frequency (a decayed run
     * whose crossings gave 208 Hz in a hand-written analyser) */
    for (int i = 0; i < n; i++) Y[i] = M + 1e-12 * unif();
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_STATIC);
    ck_assert(isnan(r.freq_Hz) && r.cycles == 0 && r.growth_per_s == 0.0);
    /* a sine with 1 % noise: the band keeps one crossing per cycle */
    sample(0.0, 1e-3, n, 0.0, -M_PI / 2);
    for (int i = 0; i < n; i++) Y[i] += 1e-2 * A * unif();
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    fprintf(stderr, "sine + 1%% noise: %s K %d  f err %.3e  amp err %.3e\n", lce_osc_state_name(r.state),
            r.cycles, r.freq_Hz / F - 1, r.amp_m / A - 1);
    ck_assert_int_eq(r.cycles, 37);
    ck_assert_int_eq(r.state, LCE_OSC_FREE_VIBRATION);
    ck_assert_double_eq_tol(r.freq_Hz / F, 1.0, 1e-4);
    ck_assert_double_eq_tol(r.amp_m / A, 1.0, 2e-2);
}
END_TEST

START_TEST(constant_and_bad_input)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    for (int i = 0; i < 100; i++) { T[i] = 0.01 * i; Y[i] = M; }
    ck_assert_int_eq(lce_osc_analyze(&o, 100, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_STATIC);
    ck_assert(r.amp_m == 0.0 && r.cycles == 0 && isnan(r.freq_Hz));
    ck_assert_double_eq_tol(r.mean_m, M, 1e-13 * fabs(M));
    ck_assert_int_eq(lce_osc_analyze(&o, 1, T, Y, NULL, NULL, NULL, &r), LCE_EARG);
    T[50] = T[49];
    ck_assert_int_eq(lce_osc_analyze(&o, 100, T, Y, NULL, NULL, NULL, &r), LCE_EARG);
    T[50] = 0.5;
    Y[7] = NAN;
    ck_assert_int_eq(lce_osc_analyze(&o, 100, T, Y, NULL, NULL, NULL, &r), LCE_EARG);
    Y[7] = M;
    o.min_cycles = 1;
    ck_assert_int_eq(lce_osc_analyze(&o, 100, T, Y, NULL, NULL, NULL, &r), LCE_EARG);
}
END_TEST

START_TEST(too_few_cycles)
{
    /* 0.15 s = 2.8 periods from a minimum: crossings at 0.25/F, 1.25/F, 2.25/F: K = 2 */
    int n = sample(0.0, 1e-3, 151, 0.0, -M_PI / 2);
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_TOO_FEW_CYCLES);
    ck_assert_int_eq(r.cycles, 2);
    ck_assert_double_eq_tol(r.freq_Hz / F, 1.0, 1e-6);  /* still measured */
    /* one swing, no full cycle: frequency unknown, amplitude = half range */
    n = sample(0.0, 1e-3, 40, 0.0, -M_PI / 2);
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_TOO_FEW_CYCLES);
    ck_assert_int_eq(r.cycles, 0);
    ck_assert(isnan(r.freq_Hz) && isnan(r.growth_per_s));
    ck_assert(r.amp_m == r.half_range_m);
}
END_TEST

START_TEST(ledger)
{
    /* constant envelope; E_kin = E0 cos^2 (largest E0 each cycle); W_light grows by P per
     * second (plus a wobble of zero mean over a cycle), W_diss likewise: a limit cycle with
     * light work per cycle P/F.  With P = 0 the same motion is a free vibration even in a
     * dissipative model. */
    int n = sample(0.0, 1e-3, 2001, 0.0, -M_PI / 2);
    const double E0 = 2e-9, P = 0.03 * E0 * F;
    /* pass 2: the light's work goes nowhere (no dissipation): growing, though the
     * envelope is constant to the tolerance; pass 3: the light takes energy out */
    static const lce_osc_state WANT[] = {LCE_OSC_LIMIT_CYCLE, LCE_OSC_FREE_VIBRATION, LCE_OSC_GROWING,
                                         LCE_OSC_DECAYING};
    for (int pass = 0; pass < 4; pass++) {
        double p = pass == 1 ? 0.0 : pass == 3 ? -P : P, pd = pass >= 2 ? 0.0 : p;
        for (int i = 0; i < n; i++) {
            double w = 2 * M_PI * F * T[i];
            EK[i] = E0 * cos(w - M_PI / 2) * cos(w - M_PI / 2);
            WL[i] = p * T[i] + 0.1 * E0 * sin(w);
            WD[i] = pd * T[i];
        }
        lce_osc_opts o;
        lce_osc_defaults(&o, L);
        o.dissipative = 1;
        lce_osc r;
        ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, WL, WD, EK, &r), LCE_OK);
        fprintf(stderr, "ledger P=%g: %s  W_light/cycle %.6e (exact %.6e)  E_cycle %.6e\n", p,
                lce_osc_state_name(r.state), r.W_light_cycle, p / F, r.E_cycle);
        ck_assert_int_eq(r.state, WANT[pass]);
        /* W_light at the crossings by linear interpolation: the wobble's chord error */
        ck_assert_double_eq_tol(r.W_light_cycle, p / F, 4e-4 * P / F);
        ck_assert_double_eq_tol(r.W_diss_cycle, pd / F, 1e-9 * P / F);
        ck_assert(isnan(r.W_num_cycle));
        ck_assert_double_eq_tol(r.E_cycle / E0, 1.0, 1e-2);
    }
}
END_TEST

START_TEST(window_start)
{
    for (int i = 0; i < 11; i++) T[i] = i;
    ck_assert_int_eq(lce_osc_window_start(11, T, 0.2), 8);
    ck_assert_int_eq(lce_osc_window_start(11, T, 0.25), 8);
    ck_assert_int_eq(lce_osc_window_start(11, T, 1.0), 0);
    ck_assert_int_eq(lce_osc_window_start(11, T, 0.0), 10);
}
END_TEST

/* Observed order: errors of frequency and amplitude against samples per period N on 10
 * cycles of a steady sine, worst of five sampling phases.  N is not an integer (N + 0.29):
 * with a whole number of samples per period every crossing would sit at the same sample
 * phase and its error would cancel exactly in the frequency. */
START_TEST(observed_order)
{
    const int Ns[4] = {12, 24, 48, 96};
    double ef[4], ea[4];
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    for (int k = 0; k < 4; k++) {
        ef[k] = ea[k] = 0.0;
        for (int ph = 0; ph < 5; ph++) {
            double dt = 1.0 / (F * (Ns[k] + 0.29));
            int n = (int)(10.6 / F / dt);
            sample(0.0, dt, n, 0.0, -M_PI / 2 + 0.37 * ph);
            lce_osc r;
            ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
            ef[k] = fmax(ef[k], fabs(r.freq_Hz / F - 1));
            ea[k] = fmax(ea[k], fabs(r.amp_m / A - 1));
        }
    }
    for (int k = 0; k < 4; k++)
        fprintf(stderr, "N %3d: freq err %.3e  amp err %.3e\n", Ns[k], ef[k], ea[k]);
    double pf = log(ef[0] / ef[2]) / log(4.0), pa = log(ea[0] / ea[2]) / log(4.0);
    fprintf(stderr, "observed order (N 12 -> 48): freq %.2f  amp %.2f\n", pf, pa);
    /* the cubic's error term is y'''' dt^4, and y'''' of a sine vanishes at its center
     * crossing: ~dt^5; the parabola's vertex error ~dt^4 (y''' vanishes at the peak) */
    ck_assert(pf > 4.5 && pf < 6.5);
    ck_assert(pa > 3.5 && pa < 4.5);
    ck_assert(ef[1] < 3e-7 && ea[1] < 2e-4);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("metrics");
    TCase *tc = tcase_create("metrics");
    tcase_add_test(tc, steady_sine);
    tcase_add_test(tc, growing_sine);
    tcase_add_test(tc, decaying_sine);
    tcase_add_test(tc, envelope_threshold);
    tcase_add_test(tc, noise);
    tcase_add_test(tc, constant_and_bad_input);
    tcase_add_test(tc, too_few_cycles);
    tcase_add_test(tc, ledger);
    tcase_add_test(tc, window_start);
    tcase_add_test(tc, observed_order);
    suite_add_tcase(s, tc);
    return check_run(s);
}
