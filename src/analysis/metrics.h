/* metrics.h -- oscillation analysis of a history held in memory (the osc_* lines of
 * summary.tsv and the columns of a sweep's sweep.tsv).
 *
 * Input: n samples (t[i], y[i]), t strictly increasing [s], y the tip's y [m], already
 * cut to the window to analyze (lce_osc_window_start finds where the final window of a
 * history starts).  Optional, same length, may be NULL: W_light and W_diss (cumulative
 * work of the photo-strains on the beam and cumulative physical dissipation [J], the
 * energy ledger) and E_kin [J].  lce_osc_analyze allocates nothing and keeps nothing:
 * two streaming passes over the caller's arrays.  The recorder below (lce_osc_rec) holds
 * the final window of a run; it allocates in lce_osc_rec_alloc only.
 *
 * Definitions, in the order they are computed (opts = lce_osc_opts):
 *   extremes   a discrete maximum/minimum y[k] (0 < k < n-1) is refined by the vertex of
 *              the parabola through samples k-1, k, k+1 (any spacing); at the window's
 *              ends the sample itself.
 *   R          half range (max y - min y)/2 over the window, refined extremes.
 *   level      pass 1: the trapezoidal time mean of y over the window; pass 2: the mean
 *              over the whole cycles found in pass 1 (removes the bias of a partial cycle).
 *   crossing   an upward crossing of the level with hysteresis band b = hysteresis * R:
 *              it counts once y has been below level - b and then rises above level + b;
 *              it sits in the last interval [t[i-1], t[i]] before that rise where y goes
 *              from below the level to at or above it, at the root of the cubic through
 *              samples i-2..i+1 (the quadratic or line where the window ends), found by
 *              safeguarded Newton inside the interval (the cubic interpolates both ends,
 *              so the root is bracketed).  Error O(dt^4) for a smooth signal (dt^5 at
 *              a sine's center, where y'''' vanishes: test_metrics measures 5.6).
 *   cycles     K = (number of crossings u_0 < ... < u_K) - 1 full cycles; osc_cycles = K.
 *   freq       K / (u_K - u_0) [Hz]; NaN when K = 0.  Under an envelope e^{sigma t}
 *              the mean is not the center: a bias of about (sigma/omega)^2.
 *   mean       the trapezoidal mean of y over [u_0, u_K] (whole cycles, linear end
 *              pieces); the window mean when K = 0.
 *   a_j        (max - min)/2 of y over cycle j = [u_j, u_{j+1}] (refined extremes), at
 *              c_j = (u_j + u_{j+1})/2.
 *   amp        a_{K-1}, the last full cycle (what the beam does at the end of the run);
 *              R when K = 0.
 *   growth     sigma = least-squares slope of ln a_j against c_j [1/s] (K >= 2, else
 *              NaN); per cycle g = sigma / freq (the change of ln amplitude per cycle).
 *   period_cv  standard deviation / mean of the periods u_{j+1} - u_j (K >= 2).
 *   ledger     W_light per cycle = (W_light(u_K) - W_light(u_0)) / K, W_light at u by
 *              linear interpolation; the same for W_diss (physical dissipation) and
 *              W_num (the time integrator's); E_cycle = mean over the cycles of the
 *              largest E_kin sample in each (the oscillation's energy: kinetic energy
 *              through the equilibrium).  NaN where the array is NULL or K = 0.
 *   swing      half range of y about its least-squares quadratic in t over the window
 *              (the motion that is not the trend of the mean).
 * Errors (about two standard deviations where statistical; each a sum of parts):
 *   freq_err   freq (2 s_P / (P sqrt K) + |dP/dt| (t_last - (u_0 + u_K)/2) / P
 *              + period_err): s_P the scatter of the periods about their linear trend
 *              in time, dP/dt that trend (the drift from the middle of the crossings,
 *              where the window's mean frequency is, to the window's end), period_err
 *              the caller's (the discretization's period error).  NaN for K < 3.
 *   amp_err    2 s_a + |growth| amp (t_last - c_{K-1}) + amp (2 pi freq h)^4 / 16
 *              + amp_err (opts): s_a the scatter of the a_j about the envelope fit
 *              below (about a line in t without one), then the envelope's change from
 *              the last cycle's centre to the window's end, the parabola's miss of a
 *              sampled peak (h the longest sample spacing), the caller's part.
 *              amp +- amp_err is the amplitude at the window's end, not the cycle's.
 * Envelope (K >= 6): a_j = A + c e^{-lam (c_j - t_last)} fitted by least squares (lam by
 *   a grid and golden section, A and c linear), over all cycles (F) and over the later
 *   half's (H).  Where both see an approach (lam > 0, c of one sign) and lam_F W >= 1/2
 *   (W the window: the fit sees enough of the curvature), the limit is extrapolated in
 *   the fit's reach, A = 2 A_H - A_F, with error |A_H - A_F| + 2 sd(A_H); the rate
 *   2 lam_H - lam_F (lam_H if not above 0); D = A_H + c_H - A is the distance left.
 *   The approach is "seen" when its error < |D|, A > static_tol scale and |D| <= A/4
 *   (near its limit: farther out the approach is not one exponential, and a decay that
 *   slows toward a slower mode looks like one: oscill_sustained at J = 17783, alpha =
 *   1.3236 fitted "a 20 um cycle" at 10 s 60 % below its amplitude and decayed to rest).
 * Curvature: ln a_j = p + q t + r t^2 fitted; the decay slows when r > 0 beyond two
 *   standard errors and the rate changes by more than a tenth over the window.
 * State, the first that applies:
 *   static          R <= static_tol * scale (no motion worth measuring), or K < min_cycles
 *                   and swing <= rest_tol * scale (a creeping mean, nothing swinging about
 *                   it: 2e-4 L = 1 um at L = 5 mm, twice the tip error of the default
 *                   tol = 1e-4 L that a run is held to: a swing the run cannot vouch for)
 *   too_few_cycles  K < min_cycles: moving, but the window holds too few cycles to say
 *                   more (freq and amp are still given when K >= 1)
 *   aperiodic       period_cv > period_tol (irregular periods: noise, chaos, a beat)
 *   growing         g > envelope_tol
 *   decaying        g < -envelope_tol
 *   With a constant envelope (|g| <= envelope_tol) and the ledger (W_light and E_kin
 *   given; W_diss, W_num count as 0 where NULL), Wl, Wd, Wn per cycle:
 *   free_vibration  |Wl| <= free_tol * E_cycle: the light does no net work
 *   limit_cycle     Wl > 0 and Wd + Wn >= Wl / 2: the light's work is what the beam
 *                   dissipates (exactly balanced on a limit cycle)
 *   growing         Wl > 0 otherwise: the light's work stays in the beam (a growth
 *                   below envelope_tol that the ledger sees)
 *   decaying        Wl < 0: the light takes energy out
 *   Without the ledger: free_vibration when the model has no physical dissipation
 *   (opts.dissipative = 0: the light's net work per cycle is then the energy change,
 *   0 for a constant envelope), else limit_cycle.
 * Then the envelope decides what is settled (settle_tol, default 1e-3 of the amplitude):
 *   limit_cycle, free_vibration with a seen approach and |D| > settle_tol A: not
 *                   settled after all: approaching_cycle (D > 0) or growing (D < 0)
 *   decaying        with a seen approach, D > 0 and A - error > rest_tol scale:
 *                   approaching_cycle (a decay toward a cycle, not to rest); else, when
 *                   the decay slows: shrinking (toward a cycle or a slower decay to rest:
 *                   not yet known; limit NaN); otherwise it heads to rest: amp_limit 0,
 *                   settle_s when the amplitude falls to static_tol scale at the
 *                   measured growth rate
 *   growing         with a seen approach and D < 0: heading to the cycle A; else the
 *                   limit is unknown (NaN: exponential growth, or too little curvature)
 *   approaching_cycle  (new with issue 22) the amplitude falls toward a cycle of amp_limit
 *   shrinking       (new with issue 22) the amplitude falls ever slower, destination unknown
 *   For a heading to a cycle: amp_limit = A +- its error and settle_s = t_last +
 *   ln(|D| / (settle_tol A)) / rate, the run time at which the envelope will be within
 *   settle_tol of A.  Settled states (lce_osc_settled: static, free_vibration,
 *   limit_cycle): amp_limit = amp (static: 0), its error amp_err plus what is left of
 *   an approach (|amp - A| + error of A; without a fit, |growth| amp W), settle_s NaN.
 * Return: LCE_OK; LCE_EARG for n < 2, t not strictly increasing, a non-finite t or y,
 * or bad options (out is then filled with NaN and state static).
 */
#ifndef LCE_METRICS_H
#define LCE_METRICS_H

typedef enum {
    LCE_OSC_STATIC = 0,
    LCE_OSC_TOO_FEW_CYCLES,
    LCE_OSC_APERIODIC,
    LCE_OSC_GROWING,
    LCE_OSC_DECAYING,
    LCE_OSC_FREE_VIBRATION,
    LCE_OSC_LIMIT_CYCLE,
    LCE_OSC_APPROACHING_CYCLE,
    LCE_OSC_SHRINKING
} lce_osc_state;

typedef struct {
    double scale;         /* length scale of y [m] (the beam length L) */
    double static_tol;    /* R <= static_tol * scale: static (default 1e-6) */
    double hysteresis;    /* crossing band as a fraction of R (default 0.1) */
    int min_cycles;       /* fewer full cycles: too_few_cycles (default 3, at least 2) */
    double period_tol;    /* period_cv above this: aperiodic (default 0.05) */
    double envelope_tol;  /* |growth per cycle| at or below this: constant (default 1e-3:
                           * an e-folding in 1000 cycles; the least-squares slope over a
                           * few tens of cycles is good to ~1e-5 for a clean signal, ~5e-4
                           * for a free vibration with its higher modes beating in) */
    double free_tol;      /* |W_light per cycle| / E_cycle at or below: free (default 1e-3) */
    int dissipative;      /* the model has physical dissipation (damping, viscosity) */
    double settle_tol;    /* an envelope within this fraction of its limit is settled
                           * (default 1e-3: the amplitude to three digits) */
    double rest_tol;      /* too few cycles and a swing about the trend of at most
                           * rest_tol * scale: static (default 2e-4: 1 um at L = 5 mm) */
    double period_err;    /* relative period error of the model's discretization (the
                           * caller's: split_tol.c), added to freq_err (default 0) */
    double amp_err;       /* absolute tip error of the model's discretization [m] (the
                           * caller's), added to amp_err (default 0) */
} lce_osc_opts;

typedef struct {
    lce_osc_state state;
    int cycles;              /* K, full cycles between the first and last crossing */
    double freq_Hz;          /* K / (u_K - u_0) */
    double amp_m;            /* half peak-to-peak of the last full cycle (R if K = 0) */
    double mean_m;           /* mean of y over the whole cycles */
    double half_range_m;     /* R */
    double growth_per_s;     /* sigma; 0 when static */
    double growth_per_cycle; /* sigma / freq */
    double period_cv;        /* scatter of the periods */
    double W_light_cycle;    /* light work per cycle [J] */
    double W_diss_cycle;     /* physical dissipation per cycle [J] */
    double W_num_cycle;      /* the time integrator's dissipation per cycle [J] */
    double E_cycle;          /* mean of the largest E_kin per cycle [J] */
    double t_first, t_last;  /* the window analyzed [s] */
    double freq_err_Hz;      /* error estimate of freq_Hz (see above); NaN when K < 2 */
    double amp_err_m;        /* error estimate of amp_m; NaN when K < 2 */
    double amp_limit_m;      /* the amplitude the envelope is heading to (NaN: unknown) */
    double amp_limit_err_m;  /* its error estimate */
    double settle_s;         /* estimated run time at which it is settled (NaN: settled,
                              * or not estimable) */
    double env_rate_per_s;   /* lambda of the envelope fit (NaN: no fit) */
    double swing_m;          /* half range of y about its quadratic trend over the window */
} lce_osc;

/* Defaults above for a beam of length `scale` [m]; dissipative = 0. */
void lce_osc_defaults(lce_osc_opts *o, double scale);

/* First index i with t[i] >= t[n-1] - frac (t[n-1] - t[0]) (0 when frac >= 1). */
int lce_osc_window_start(int n, const double *t, double frac);

/* Analyze the window (see the definitions above).  W_light, W_diss, E_kin may be NULL. */
int lce_osc_analyze(const lce_osc_opts *o, int n, const double *t, const double *y,
                    const double *W_light, const double *W_diss, const double *E_kin,
                    lce_osc *out);
/* The same with the time integrator's dissipation W_num too (may be NULL). */
int lce_osc_analyze_num(const lce_osc_opts *o, int n, const double *t, const double *y,
                        const double *W_light, const double *W_diss, const double *W_num,
                        const double *E_kin, lce_osc *out);

/* "static", "too_few_cycles", ... (the osc_state values of summary.tsv).  Settled:
 * static, free_vibration, limit_cycle; the others are not (lce_osc_settled). */
const char *lce_osc_state_name(lce_osc_state s);
int lce_osc_settled(lce_osc_state s);

/* ---- the final window of a run, recorded while it runs ------------------------------
 * Rows (t, y, E_kin and, with the ledger, W_light, W_diss, W_num) with t >= t_from, in
 * column arrays taken at alloc (cap rows each; the ledger's only when ledger = 1).  Past cap
 * rows the oldest go (a ring) and `dropped` counts them: the analysis then covers the
 * last cap rows.  A row at or before the last one kept is ignored (a continued run
 * that sends its restart row again), so t stays strictly increasing; rows before
 * t_from are ignored too.  Pushing allocates nothing; lce_osc_rec_analyze puts the
 * ring in time order in place and analyzes it (lce_osc_analyze; E_kin is passed, the
 * ledger arrays only when ledger = 1). */
typedef struct {
    long cap;              /* rows the arrays hold */
    long n;                /* rows held (<= cap) */
    long head;             /* index of the oldest row when the ring is full */
    long dropped;          /* rows that fell out of a full ring */
    double t_from;         /* the window's start [s] */
    int ledger;            /* wl, wd, wn recorded */
    double *t, *y, *ek, *wl, *wd, *wn;
} lce_osc_rec;

/* NULL with *rc = LCE_EARG (cap < 1 or > INT_MAX) or LCE_ENOMEM; *rc = LCE_OK otherwise. */
lce_osc_rec *lce_osc_rec_alloc(long cap, double t_from, int ledger, int *rc);
void lce_osc_rec_free(lce_osc_rec *r);
void lce_osc_rec_push(lce_osc_rec *r, double t, double y, double ek, double wl, double wd, double wn);
/* LCE_OK, or LCE_EARG when fewer than 2 rows are held (out: NaN, too_few_cycles). */
int lce_osc_rec_analyze(lce_osc_rec *r, const lce_osc_opts *o, lce_osc *out);

#endif
