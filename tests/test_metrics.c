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
    double ef[4], ea[4], wa[4] = {0};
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
            /* the stated errors bound these (the parabola's miss: A (w h)^4 / 16) */
            ck_assert_double_le(fabs(r.freq_Hz - F), r.freq_err_Hz);
            ck_assert_double_le(fabs(r.amp_m - A), r.amp_err_m);
            wa[k] = fmax(wa[k], fabs(r.amp_m - A) / r.amp_err_m);
        }
    }
    for (int k = 0; k < 4; k++)
        fprintf(stderr, "N %3d: freq err %.3e  amp err %.3e (%.2f of the stated)\n", Ns[k], ef[k], ea[k], wa[k]);
    double pf = log(ef[0] / ef[2]) / log(4.0), pa = log(ea[0] / ea[2]) / log(4.0);
    fprintf(stderr, "observed order (N 12 -> 48): freq %.2f  amp %.2f\n", pf, pa);
    /* the cubic's error term is y'''' dt^4, and y'''' of a sine vanishes at its center
     * crossing: ~dt^5; the parabola's vertex error ~dt^4 (y''' vanishes at the peak) */
    ck_assert(pf > 4.5 && pf < 6.5);
    ck_assert(pa > 3.5 && pa < 4.5);
    ck_assert(ef[1] < 3e-7 && ea[1] < 2e-4);
}
END_TEST

/* y = M + (Ainf + c e^{-t/tau}) sin(2 pi F t - pi/2) at n samples t = t0 + i dt. */
static int sample_approach(double t0, double dt, int n, double Ainf, double c, double tau)
{
    for (int i = 0; i < n; i++) {
        T[i] = t0 + i * dt;
        Y[i] = M + (Ainf + c * exp(-T[i] / tau)) * sin(2 * M_PI * F * T[i] - M_PI / 2);
    }
    return n;
}

/* The envelope's own approach, A(t) = Ainf + c e^{-t/tau} over 2 s (37 cycles), tau = 2 s
 * (lam W = 1): from above the state is approaching_cycle, from below growing, both not
 * settled; the limit within its stated error of Ainf, and the settle time within 2 % of
 * the exact tau ln(|c| / (settle_tol Ainf)) (the envelope of this signal is one exponential,
 * so the extrapolation over the fit's reach has nothing to correct: the error is the
 * fit's own). */
START_TEST(approach_to_a_cycle)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    o.dissipative = 1;
    const double Ainf = 1e-3, tau = 2.0, cs[2] = {0.2e-3, -0.3e-3};
    for (int k = 0; k < 2; k++) {
        int n = sample_approach(0.0, 1e-3, 2001, Ainf, cs[k], tau);
        lce_osc r;
        ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
        double ts = tau * log(fabs(cs[k]) / (o.settle_tol * Ainf));
        fprintf(stderr, "approach c = %+.1e: %s, limit %.7e +- %.2e (exact %.7e), rate %.5f/s (exact %.5f), "
                "settle %.4f s (exact %.4f), amp %.6e +- %.2e\n", cs[k], lce_osc_state_name(r.state), r.amp_limit_m,
                r.amp_limit_err_m, Ainf, r.env_rate_per_s, 1 / tau, r.settle_s, ts, r.amp_m, r.amp_err_m);
        ck_assert_int_eq(r.state, cs[k] > 0 ? LCE_OSC_APPROACHING_CYCLE : LCE_OSC_GROWING);
        ck_assert(!lce_osc_settled(r.state));
        ck_assert_double_le(fabs(r.amp_limit_m - Ainf), r.amp_limit_err_m);
        ck_assert_double_lt(r.amp_limit_err_m, 1e-3 * Ainf);   /* and it says something */
        ck_assert_double_eq_tol(r.env_rate_per_s * tau, 1.0, 2e-2);
        ck_assert_double_eq_tol(r.settle_s / ts, 1.0, 2e-2);
        /* the amplitude at the window's end (the envelope there) within its error */
        double a_end = Ainf + cs[k] * exp(-T[n - 1] / tau);
        ck_assert_double_le(fabs(r.amp_m - a_end), r.amp_err_m);
    }
    /* slow enough that the growth a cycle, 5.3e-4, is inside envelope_tol (the former
     * rule: limit_cycle), but 1.1 % away from the limit at the window's end: not settled */
    int n = sample_approach(0.0, 1e-3, 2001, Ainf, 0.03e-3, tau);
    lce_osc r;
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    fprintf(stderr, "slow approach: growth %.2e a cycle: %s, limit %.6e\n", r.growth_per_cycle,
            lce_osc_state_name(r.state), r.amp_limit_m);
    ck_assert_double_lt(fabs(r.growth_per_cycle), o.envelope_tol);
    ck_assert_int_eq(r.state, LCE_OSC_APPROACHING_CYCLE);
    ck_assert_double_le(fabs(r.amp_limit_m - Ainf), r.amp_limit_err_m);
    /* within settle_tol of the limit: settled, the limit is the amplitude */
    n = sample_approach(0.0, 1e-3, 2001, Ainf, 0.2e-3 * exp(-8.0), tau);
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_LIMIT_CYCLE);
    ck_assert(r.amp_limit_m == r.amp_m && isnan(r.settle_s));
}
END_TEST

/* A pure exponential decay heads to rest: decaying, limit 0, settled (static) once the
 * amplitude is below static_tol L, at t = ln(A / (static_tol L)) / 0.5 = 24.41 s; a pure
 * exponential growth: growing, nothing to head to (NaN). */
START_TEST(decay_to_rest_and_unbounded_growth)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    int n = sample(0.0, 1e-3, 2001, -0.5, -M_PI / 2);
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    double ts = log(A / (o.static_tol * L)) / 0.5;
    fprintf(stderr, "decay to rest: %s, limit %g, settle %.4f s (exact %.4f)\n", lce_osc_state_name(r.state),
            r.amp_limit_m, r.settle_s, ts);
    ck_assert_int_eq(r.state, LCE_OSC_DECAYING);
    ck_assert(r.amp_limit_m == 0.0);
    ck_assert_double_eq_tol(r.settle_s / ts, 1.0, 2e-3);
    n = sample(0.0, 1e-3, 2001, 0.5, -M_PI / 2);
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_GROWING);
    ck_assert(isnan(r.amp_limit_m) && isnan(r.settle_s));
}
END_TEST

/* The stated errors bound the actual ones and are not far above them: a steady sine
 * with white noise of 1 % of A on y (10 seeds), and a frequency that drifts by 1 % over
 * the window (the window mean against the end's frequency).  Also the model's part:
 * period_err and amp_err add as given. */
START_TEST(errors_bound_the_error)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    double wf = 0.0, wa = 0.0, rf = INFINITY, ra = INFINITY;
    for (int seed = 0; seed < 10; seed++) {
        lcg = 1000 + seed;
        int n = sample(0.0, 1e-3, 2001, 0.0, -M_PI / 2 + 0.3 * seed);
        for (int i = 0; i < n; i++) Y[i] += 1e-2 * A * unif();
        ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
        double ef = fabs(r.freq_Hz - F), ea = fabs(r.amp_m - A);
        wf = fmax(wf, ef / r.freq_err_Hz);
        wa = fmax(wa, ea / r.amp_err_m);
        rf = fmin(rf, r.freq_err_Hz);
        ra = fmin(ra, r.amp_err_m);
        ck_assert_double_le(ef, r.freq_err_Hz);
        ck_assert_double_le(ea, r.amp_err_m);
    }
    fprintf(stderr, "sine + 1%% noise, 10 seeds: worst error / stated: freq %.2f, amp %.2f; smallest stated "
            "%.2e Hz, %.2e m\n", wf, wa, rf, ra);
    /* the noise's scatter of a cycle's extremes is ~1 % of A, the frequency's ~1e-4 */
    ck_assert_double_lt(ra, 0.05 * A);
    ck_assert_double_lt(rf, 1e-3 * F);
    /* frequency F (1 + 0.01 t / 2) over 2 s: the window's mean is 0.5 % below the end's */
    for (int i = 0; i < 2001; i++) {
        T[i] = 1e-3 * i;
        Y[i] = M + A * sin(2 * M_PI * F * (T[i] + 0.005 * T[i] * T[i] / 2.0) - M_PI / 2);
    }
    ck_assert_int_eq(lce_osc_analyze(&o, 2001, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    double f_end = F * (1.0 + 0.005 * T[2000]);
    fprintf(stderr, "drifting frequency: %.6f Hz +- %.2e, at the end %.6f Hz\n", r.freq_Hz, r.freq_err_Hz, f_end);
    ck_assert_double_le(fabs(r.freq_Hz - f_end), r.freq_err_Hz);
    ck_assert_double_lt(r.freq_err_Hz, 1.02 * fabs(r.freq_Hz - f_end));   /* the drift is all of it */
    double e0 = r.freq_err_Hz, a0 = r.amp_err_m;
    o.period_err = 1e-3;
    o.amp_err = 1e-7;
    ck_assert_int_eq(lce_osc_analyze(&o, 2001, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_double_eq_tol(r.freq_err_Hz - e0, 1e-3 * r.freq_Hz, 1e-12);
    ck_assert_double_eq_tol(r.amp_err_m - a0, 1e-7, 1e-15);
}
END_TEST

/* A beam at rest whose mean creeps (bending on under the light), with a wiggle of
 * 0.3 um about the trend: too few cycles, nothing that swings: static.  A wiggle of 3 um
 * is more than rest_tol L (1 um): too_few_cycles. */
START_TEST(creeping_rest_is_static)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    lce_osc r;
    const double wig[2] = {0.3e-6, 3e-6};
    for (int k = 0; k < 2; k++) {
        for (int i = 0; i < 2001; i++) {
            T[i] = 8.0 + 1e-3 * i;
            Y[i] = M + 2e-4 * (T[i] - 8.0) - 3e-5 * (T[i] - 8.0) * (T[i] - 8.0) + wig[k] * sin(2 * M_PI * 0.7 * T[i]);
        }
        ck_assert_int_eq(lce_osc_analyze(&o, 2001, T, Y, NULL, NULL, NULL, &r), LCE_OK);
        fprintf(stderr, "creep + %.1e m wiggle: %s, half range %.3e m, swing %.3e m\n", wig[k],
                lce_osc_state_name(r.state), r.half_range_m, r.swing_m);
        ck_assert_double_gt(r.half_range_m, 1e2 * o.rest_tol * L);
        ck_assert_double_eq_tol(r.swing_m, wig[k], 0.05 * wig[k]);
        ck_assert_int_eq(r.state, k ? LCE_OSC_TOO_FEW_CYCLES : LCE_OSC_STATIC);
    }
}
END_TEST

/* More cycles than the fit's slots (512): 40 s, 748 cycles, merged in pairs once; the
 * approach A(t) = Ainf + c e^{-t/tau}, tau = 15 s, from above, found as with one slot a
 * cycle (limit within its error, settle time within 2 %). */
START_TEST(many_cycles_merged)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    o.dissipative = 1;
    const double Ainf = 1e-3, c = 0.5e-3, tau = 15.0;
    int n = sample_approach(0.0, 1e-3, 40001, Ainf, c, tau);
    lce_osc r;
    ck_assert_int_eq(lce_osc_analyze(&o, n, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    double ts = tau * log(c / (o.settle_tol * Ainf));
    fprintf(stderr, "748 cycles: %s K %d, limit %.7e +- %.2e, rate %.5f/s (exact %.5f), settle %.3f s (exact %.3f)\n",
            lce_osc_state_name(r.state), r.cycles, r.amp_limit_m, r.amp_limit_err_m, r.env_rate_per_s, 1 / tau,
            r.settle_s, ts);
    ck_assert_int_gt(r.cycles, 512);
    ck_assert_int_eq(r.state, LCE_OSC_APPROACHING_CYCLE);
    ck_assert_double_le(fabs(r.amp_limit_m - Ainf), r.amp_limit_err_m);
    ck_assert_double_lt(r.amp_limit_err_m, 1e-3 * Ainf);
    ck_assert_double_eq_tol(r.env_rate_per_s * tau, 1.0, 2e-2);
    ck_assert_double_eq_tol(r.settle_s / ts, 1.0, 2e-2);
}
END_TEST

/* Growth of the Landau form dA/dt = s A (1 - A^2 / Ainf^2) (a supercritical Hopf
 * bifurcation's amplitude: not one exponential), s = 0.25/s, seen over 2-s windows from
 * A = 0.3 Ainf (near the inflection: too little curvature for a limit) to 0.95 Ainf
 * (the exponential tail): wherever a limit is given it is within its error of Ainf. */
START_TEST(landau_growth_limit_within_its_error)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    o.dissipative = 1;
    const double Ainf = 1e-3, sg = 0.25;
    int given = 0, nan = 0;
    for (int k = 0; k < 12; k++) {
        double t0 = 2.0 * k;   /* A(0) = 0.3 Ainf */
        const double q = Ainf * Ainf / (0.3e-3 * 0.3e-3) - 1.0;
        for (int i = 0; i < 2001; i++) {
            T[i] = t0 + 1e-3 * i;
            double a = Ainf / sqrt(1.0 + q * exp(-2.0 * sg * T[i]));
            Y[i] = M + a * sin(2 * M_PI * F * T[i] - M_PI / 2);
        }
        lce_osc r;
        ck_assert_int_eq(lce_osc_analyze(&o, 2001, T, Y, NULL, NULL, NULL, &r), LCE_OK);
        fprintf(stderr, "Landau [%4.1f, %4.1f] s: %s, amp %.4e, limit %.6e +- %.1e\n", t0, t0 + 2, lce_osc_state_name(r.state),
                r.amp_m, r.amp_limit_m, r.amp_limit_err_m);
        if (isnan(r.amp_limit_m)) { nan++; continue; }
        given++;
        ck_assert_double_le(fabs(r.amp_limit_m - Ainf), r.amp_limit_err_m);
    }
    ck_assert_int_gt(nan, 0);     /* the early windows: no limit */
    ck_assert_int_gt(given, 4);   /* the late ones: a limit */
}
END_TEST

/* A decay that slows toward a slower mode, A = 0.6 e^{-t/0.8 s} + 0.4 e^{-t/10 s} (mm),
 * over 2 s: heading to rest in the end, but a window sees a fall that flattens, as an
 * approach to a cycle would: shrinking (destination not known), neither a cycle (the
 * fitted limit is far below the amplitude) nor rest.  The onset map's upper-edge points
 * did this at 10 s (J = 17783, alpha = 1.3236: at rest by 80 s). */
START_TEST(slowing_decay_is_shrinking)
{
    lce_osc_opts o;
    lce_osc_defaults(&o, L);
    o.dissipative = 1;
    for (int i = 0; i < 2001; i++) {
        T[i] = 1e-3 * i;
        double a = 0.6e-3 * exp(-T[i] / 0.8) + 0.4e-3 * exp(-T[i] / 10.0);
        Y[i] = M + a * sin(2 * M_PI * F * T[i] - M_PI / 2);
    }
    lce_osc r;
    ck_assert_int_eq(lce_osc_analyze(&o, 2001, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    fprintf(stderr, "slowing decay: %s, amp %.4e, limit %g, settle %g\n", lce_osc_state_name(r.state), r.amp_m,
            r.amp_limit_m, r.settle_s);
    ck_assert_int_eq(r.state, LCE_OSC_SHRINKING);
    ck_assert(!lce_osc_settled(r.state));
    ck_assert(isnan(r.amp_limit_m) && isnan(r.settle_s));
    /* the same two modes decaying at one rate: straight in ln A, decaying to rest */
    for (int i = 0; i < 2001; i++) {
        double a = 1e-3 * exp(-T[i] / 0.8);
        Y[i] = M + a * sin(2 * M_PI * F * T[i] - M_PI / 2);
    }
    ck_assert_int_eq(lce_osc_analyze(&o, 2001, T, Y, NULL, NULL, NULL, &r), LCE_OK);
    ck_assert_int_eq(r.state, LCE_OSC_DECAYING);
    ck_assert(r.amp_limit_m == 0.0);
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
    tcase_add_test(tc, approach_to_a_cycle);
    tcase_add_test(tc, decay_to_rest_and_unbounded_growth);
    tcase_add_test(tc, errors_bound_the_error);
    tcase_add_test(tc, creeping_rest_is_static);
    tcase_add_test(tc, many_cycles_merged);
    tcase_add_test(tc, landau_growth_limit_within_its_error);
    tcase_add_test(tc, slowing_decay_is_shrinking);
    suite_add_tcase(s, tc);
    return check_run(s);
}
