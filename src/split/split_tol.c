/* split_tol.c -- the discretization chosen from the accuracy key `tol` (issue 11 item 3):
 * the layers and elements follow the physics of the variant, not the scene file.
 *
 * n_z: the layers the optical thickness h/d asks for (the chemical curvature's measured
 * error model, photochem.c) and the thermal curvature's second-order model (heat.c).
 * n_s (quasi-static clamped-free on a uniform mesh): the rod method's order p (4 for the
 * order-4 closed form, 2 for Newton: gravity, tip loads) and the variant's turning Theta
 * (an a-priori bound: the largest spontaneous curvature one fully lit column reaches in
 * t_end, times the lit length; the linear elastica's tip angle under gravity and tip
 * loads; tip_angle0), with the measured model e = K_p Theta / n_s^p on the tip in units
 * of L (tests/refcmp.sh; docs/accuracy.md), taken with a factor 2 to spare.
 * A value the scene file (or the table) gives is a floor, raised where the variant needs
 * more; a value set on the command line is taken as it is (then a warning if coarse).
 * Where Newton replaces the order-4 closed form and n_s is raised, quad_s 2 -> 1 too
 * (unless set on the command line): the same order at half the cross-sections.
 * dt (quasi-static, decay = on): the largest step the cis update's measured second-order
 * error model allows (choose_dt below); same policy: the scene's dt is a ceiling lowered
 * where the variant needs it, a dt set on the command line is taken (a warning if coarse);
 * with adapt = on the ceiling then follows the kinetics' actual rate and grows back toward
 * the scene's dt once the beam has saturated (lce_split_dt_follow, called by split.c).
 * Dynamics (inertia = on, adapt = on, clamped-free, uniform mesh): n_s and the dt ceiling
 * from the first mode's phase drift over the run (choose_vib below). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "heat.h"
#include "output.h"
#include "photochem.h"
#include "rod.h"
#include "split_impl.h"

/* The tip error of n_s uniform elements [L] (measured on bend, t_end = 16 s, n_z = 6, the
 * scene's dt, against n_s = 384 so the n_s error alone; the upper envelope over n_s = 4 ..
 * 96; docs/accuracy.md "n_s under large turning"), from the parts of the turning bound
 * Theta (light Th_l, the beam's weight Th_g, the tip loads Th_t, tip_angle0):
 *  order 4 (closed form), the light's angle of incidence smooth along S (cos(theta + alpha)
 *    keeps its sign): e = K4 Theta^5 / n^4 (e n^4 / Theta^5 at Theta = 0.61, 1.2, 1.5, 1.6
 *    rad: 0.88e-3, 1.05e-3, 1.45e-3, 1.4e-3; the curvature varies along S on the length
 *    1/kappa over which the light's incidence turns, so the error goes as (Theta/n)^4
 *    times Theta);
 *  order 4 where the incidence can cross zero (the interval alpha +- Theta holds an odd
 *    multiple of pi/2): the face lit switches at the point where theta + alpha = +-pi/2, a
 *    kink of the source along S that the sections resolve at second order: e = KG
 *    Theta^2.65 / n^2 (C_ch = 1.5e-2, 3e-2, 5e-2: Theta 2.3, 4.6, 7.7 rad, e n^2 up to
 *    0.018, 0.11, 0.43, erratic from n to n by up to 10x below that);
 *  shadow = on: the shade's edge (possible only where the incidence crosses zero: else the
 *    beam's projection across the light is monotone) is a jump of the source: e = KSH
 *    Theta^3 / n^2 (Theta 2.3, 4.6: e n^2 0.034, 0.28; order 2.0 from n = 6 to 48);
 *  order 2 (Newton: gravity, tip loads): e = (A_L (Th_l + |tip_angle0|) + A_G Th_g + A_T
 *    Th_t)^2 / n^2, the linear-theta element's error in its per-element turning: light alone
 *    (rod_solver = newton) e n^2 / Th_l^2 0.019, 0.022 at 1.2, 4.6 rad (the kink included);
 *    the weight alone 0.076 at 0.29 rad; a tip force alone 0.121 at 0.9 rad, a tip mass's
 *    weight 0.07; combined (light + tip force, light + tip mass, at C_ch = 8e-3 and 3e-2)
 *    within 1.6 .. 2.8x below the sum.  Before (e = 0.027 Theta / n^2, fitted on gravity
 *    alone) the tip force's e n^2 / Theta was 2.7x above it, the grazing closed form's
 *    (e = 0.0023 Theta / n^4 then) 150x (C_ch = 3e-2: 6 elements "enough", 2.2e-3 L). */
#define K4 1.6e-3    /* each constant ~10 % above the envelope measured */
#define KG 2.1e-3
#define KSH 3.2e-3
#define A_L 0.16
#define A_G 0.28
#define A_T 0.36

static int key_index(const char *name)
{
    for (int k = 0; k < lce_params_nkeys(); k++)
        if (!strcmp(lce_params_key(k), name)) return k;
    return -1;
}

static int on_command_line(const lce_params *p, const char *name)
{
    int k = key_index(name);
    return k >= 0 && p->line_of[k] < 0;
}

/* A value kept, for discretization_chosen: "kept" where it is enough (a scene file's value,
 * or the table's, is a floor the choice did not need to raise); "as set on the command
 * line" where it is coarser than the model asks (only a command-line value binds). */
static const char *kept(int coarse) { return coarse ? "as set on the command line" : "kept"; }

/* The largest |spontaneous curvature| (chemical part) of one column under the full J over
 * t_end: steps growing geometrically from 1e-6 t_end (with decay = off n_c depends on the
 * fluence only, and the update is exact for any step).  One allocation, freed here. */
static double kappa_light_max(const lce_params *p, int n_z, double *rate0)
{
    lce_params q = *p;
    q.n_z = n_z < 16 ? 16 : n_z;
    q.effects = LCE_FX_CHEMICAL;
    int rc;
    lce_photo *ph = lce_photo_alloc(&q, 1, &rc);
    if (!ph) return -1.0;   /* no memory (the caller says LCE_ENOMEM) */
    const double J = p->J;
    const signed char face = 1;
    double t = 0.0, dt = 1e-6 * p->t_end, km = 0.0;
    while (t < p->t_end) {
        if (t + dt > p->t_end) dt = p->t_end - t;
        if (lce_photo_step(ph, dt, &J, &face, &J, &face) != LCE_OK) { km = NAN; break; }
        lce_photo_accept(ph);
        double eb, ks;
        lce_photo_strain(&q, 1, q.n_z, ph->nc0, NULL, &eb, &ks);
        km = fmax(km, fabs(ks));
        if (rate0 && t == 0.0) *rate0 = fabs(ks) / dt;   /* the rate at t = 0+ (n_c ~ Gamma J t) */
        t += dt;
        dt *= 1.05;
    }
    lce_photo_free(ph);
    return km;
}

/* The parts of the turning bound [rad]: the light's (chemical, into chem the chemical part
 * alone; thermal), the beam's weight, the tip loads (force and the tip mass's weight),
 * |tip_angle0|. */
typedef struct {
    double chem, light, grav, tip, arc;
} turn_parts;

static int turning_parts(const lce_params *p, turn_parts *tp)
{
    *tp = (turn_parts){0.0, 0.0, 0.0, 0.0, 0.0};
    if (p->effects != LCE_FX_THERMAL && p->J > 0.0 && p->Gamma > 0.0) {
        const double k = kappa_light_max(p, p->n_z, NULL);
        if (k < 0.0) return -1;
        tp->light = tp->chem = k * p->L * (p->lit_to - p->lit_from);
    }
    if (p->effects != LCE_FX_CHEMICAL) tp->light += lce_heat_kappa_th0(p) * p->L * (p->lit_to - p->lit_from);
    const double EI = p->E * p->w * p->h * p->h * p->h / 12.0, L = p->L;
    tp->grav = fabs(p->gravity) * p->rho * p->w * p->h * L * L * L / (6.0 * EI);
    tp->tip = fabs(p->gravity) * p->tip_mass * L * L / (2.0 * EI) + hypot(p->tip_force_x, p->tip_force_y) * L * L / (2.0 * EI);
    tp->arc = fabs(p->tip_angle0);
    return 0;
}

static double parts_sum(const turn_parts *tp) { return tp->light + tp->grav + tp->tip + tp->arc; }

/* The turning bound, and its chemical part (the light's spontaneous curvature) into *chem. */
static double turning(const lce_params *p, double *chem)
{
    turn_parts tp;
    if (turning_parts(p, &tp) < 0) return -1.0;
    *chem = tp.chem;
    return parts_sum(&tp);
}

double lce_split_turning(const lce_params *p)
{
    double chem;
    return turning(p, &chem);
}

/* Whether the light's incidence cos(theta + alpha) can cross zero on the beam: theta within
 * +-Theta, so some odd multiple of pi/2 in [alpha - Theta, alpha + Theta]. */
static int grazing(const lce_params *p, double theta)
{
    const double PI = 3.141592653589793;
    if (!(p->J > 0.0)) return 0;
    const double lo = (p->alpha - theta) / PI - 0.5, hi = (p->alpha + theta) / PI - 0.5;
    return floor(hi) >= ceil(lo);
}

/* The tip error model [L] of n uniform elements of a method of the given order (above). */
static double ns_error(const lce_params *p, const turn_parts *tp, double n, int order)
{
    const double th = parts_sum(tp);
    const int graze = grazing(p, th);
    const int shade = p->shadow && graze && tp->light > 0.0;
    double e;
    if (order >= 4) {
        e = K4 * pow(th, 5.0) / pow(n, 4.0);
        if (graze) e = fmax(e, KG * pow(th, 2.65) / (n * n));
    } else {
        const double a = A_L * (tp->light + tp->arc) + A_G * tp->grav + A_T * tp->tip;
        e = a * a / (n * n);
    }
    if (shade) e = fmax(e, KSH * th * th * th / (n * n));
    return e;
}

/* The n_s the tip error model asks for: e <= tol/2 (bisection on the model, monotone in n). */
static int ns_needed(const lce_params *p, const turn_parts *tp, int order, double tol)
{
    if (!(ns_error(p, tp, 1.0, order) > 0.5 * tol)) return 1;
    if (ns_error(p, tp, 4096.0, order) > 0.5 * tol) return 4096;
    int lo = 1, hi = 4096;   /* e(lo) > tol/2 >= e(hi) */
    while (hi - lo > 1) {
        const int m = (lo + hi) / 2;
        if (ns_error(p, tp, m, order) > 0.5 * tol) lo = m;
        else hi = m;
    }
    return hi;
}

double lce_split_ns_error(const lce_params *p, int n_s, int order)
{
    turn_parts tp;
    if (turning_parts(p, &tp) < 0) return -1.0;
    return ns_error(p, &tp, n_s, order);
}

static int nz_needed(const lce_params *p, double tol)
{
    int need = 1;
    if (p->effects != LCE_FX_THERMAL) need = lce_photo_nz_needed(p, tol);
    if (p->effects != LCE_FX_CHEMICAL) {
        int n = 2;
        while (n < 10000 && 2.0 * lce_heat_nz_tip_error(p, n) > tol) n++;
        if (n > need) need = n;
    }
    return need;
}

/* ---- the time step ---------------------------------------------------------------- */

/* decay = on: the cis update of eq. (2) holds the layer intensity at the trapezoid of its
 * two ends over a step (photochem.c), second order in dt at the kinetics' rates: n_c
 * moves at most at Gamma J and relaxes at Gamma J + 1/tau, so the local error goes with
 * dt^3 Gamma J (Gamma J + 1/tau) and the global one with dt^2 times that.  Measured
 * (docs/accuracy.md: bend and photostress at fixed steps against dt-refined runs, the
 * time error alone; J = 40 .. 4e4, h = 10, 50 um, tau = 0.1, 1, 1e4 s; order 2.0):
 *   tip [L]:      e = KT_TIP Theta_ch dt^2 Gamma J (Gamma J + 1/tau), Theta_ch the
 *                 light's part of the turning bound (e/(Theta_ch dt^2 rate^2) 0.005 ..
 *                 0.026, the largest at J = 4000 where the first step's error leads);
 *   stress [of the saturation]: e = KT_STRESS dt^2 Gamma J (Gamma J + 1/tau) (effects
 *                 = chemical: 0.0073 .. 0.0075 at J = 400, 4000).
 * The adaptive controller does not replace this bound: its estimate (the strain moments'
 * third differences) misses the lag of a thick beam's bleaching front (bend h = 50 um,
 * J = 4000: 5.1e-4 L at rtol = 1e-4, 6.6e-5 L even at rtol = 1e-6); it only shortens the
 * steps below the ceiling.  decay = off updates n_c exactly for a constant intensity:
 * what is left (the intensity the beam's angle changes) the controller sees and keeps
 * (J = 4000, 4e4: 1.6e-5, 1.2e-5 L at the scene's dt), so no ceiling is taken there. */
#define KT_TIP 0.027
#define KT_STRESS 0.008

/* Gamma J (Gamma J + 1/tau) [1/s^2], 0 where the ceiling does not apply. */
static double kinetic_rate2(const lce_params *p)
{
    /* effects = thermal bends a free tip by the heat alone (no light's curvature to err
     * on); clamped-clamped its stress follows the heat source, which follows n_c (below) */
    if (!p->decay || p->inertia || (p->effects == LCE_FX_THERMAL && p->bc == LCE_BC_CLAMPED_FREE) ||
        !(p->J > 0.0) || !(p->Gamma > 0.0))
        return 0.0;
    const double gj = p->Gamma * p->J;
    return gj * (gj + (p->tau > 0.0 ? 1.0 / p->tau : 0.0));
}

/* The coupling term (issue 21 item 3): the heat source zeta J (1 - n_c) of eq. (4) follows
 * the bleaching at the same rates, and with it the mean temperature and the thermal
 * stress; KT_STRESS, measured with effects = chemical, does not hold it, nor did the heat
 * stage's own bound (a constant source).  Measured on photostress, effects = thermal,
 * fixed steps against dt = 2.5e-5 s (n_z = 32), of the saturation stress:
 * e/(dt^2 (Gamma J)^2) = 0.013 at J = 400 (dt = 0.05 .. 0.0125), 0.042, 0.045 at J = 4e4
 * (dt = 4e-3, 2e-3), 0.052, 0.054 at J = 1e5; effects = both at tol's old ceiling
 * (J = 4e4, dt 1.9e-3 s): 3.1e-4 against tol = 1e-4, with no warning. */
#define KT_HEAT 0.06

double lce_split_dt_error(const lce_params *p, double dt, double theta_ch)
{
    const double k = p->bc == LCE_BC_CLAMPED_FREE ? KT_TIP * theta_ch
                   : (p->effects == LCE_FX_CHEMICAL ? 0.0 : KT_HEAT) + (p->effects == LCE_FX_THERMAL ? 0.0 : KT_STRESS);
    return k * dt * dt * kinetic_rate2(p);
}

/* The ceiling after a step whose kinetics moved n_c at most at `rate` [1/s] (issue 21 item
 * 3): the model above takes the rate at its largest, Gamma J (an unbleached layer under
 * the full J); once the beam has saturated the layers move far slower and the step can
 * grow.  The error the update leaves per unit time goes with dt^2 times the forcing's
 * second derivative, ~ dt^2 lambda^2 rate (lambda = Gamma J + 1/tau); with dt = dt_base
 * (Gamma J / rate)^(1/3) it goes with rate^(1/3), whose integral over the bleaching's
 * exponential decay is 3x that of the fixed ceiling's, and the fixed ceiling's budget is
 * tol/2: so dt_base is taken 3^(1/2) below the fixed ceiling while the rate is at its
 * largest, and is at most cap (the scene's dt), at least dt_base. */
double lce_split_dt_follow(const lce_params *p, double dt_base, double rate, double cap)
{
    const double gj = p->Gamma * p->J;
    if (!(gj > 0.0)) return cap;
    const double base = dt_base / sqrt(3.0);
    if (!(rate > 0.0)) return cap;
    return fmin(cap, fmax(base, base * cbrt(gj / rate)));
}

/* The heat stage's CN substeps (heat.h lce_heat_set_substep).  CN's error on the slowest,
 * near-uniform mode of the heat equation (rate lambda <= 2 G_b/(rho c_s h): 2.5 /s for
 * photostress, where it is the mean temperature that sets the thermal stress) is smooth,
 * second order in x = lambda dt, and invisible to the controller.  Measured on photostress
 * (the heat stage's time error alone: the same steps with 1024 heat substeps; docs/
 * accuracy.md): e = KH_STRESS x_sub^2 of the saturation at most (J = 4000, x_sub = 0.02;
 * 1000, 4000 at 0.04: 0.0075, 0.015), kept within tol/4. */
#define KH_STRESS 0.024

double lce_split_heat_xsub(const lce_params *p)
{
    return p->tol > 0.0 ? sqrt(0.25 * p->tol / KH_STRESS) : 0.0;
}

/* The largest step: e(dt) <= tol/2, two significant digits (rounded down), kept at or
 * above dt_min and at most 1e8 steps over the run. */
static double dt_needed(const lce_params *p, double theta_ch, double tol)
{
    const double e1 = lce_split_dt_error(p, 1.0, theta_ch);
    if (!(e1 > 0.0)) return INFINITY;
    double dt = sqrt(0.5 * tol / e1);
    const double dec = pow(10.0, floor(log10(dt)) - 1.0);
    dt = floor(dt / dec * (1.0 + 1e-12)) * dec;
    return fmax(dt, fmax(p->dt_min, 1e-8 * p->t_end));
}

/* The step from tol (quasi-static only: dynamics take theirs in choose_vib); theta_ch < 0: not
 * computed yet (the n_s choice did not run). */
static int choose_dt(const lce_params *in, lce_params *out, lce_warnings *w, char *buf, size_t len,
                     size_t *o, double theta_ch)
{
    if (!(kinetic_rate2(in) > 0.0)) return LCE_OK;
    if (theta_ch < 0.0 && in->bc == LCE_BC_CLAMPED_FREE && turning(out, &theta_ch) < 0.0) return LCE_ENOMEM;
    const double need = dt_needed(in, theta_ch, in->tol), gj = in->Gamma * in->J;
    if (!isfinite(need)) return LCE_OK;   /* no light's curvature to err on */
    const char *unit = in->bc == LCE_BC_CLAMPED_FREE ? "L on the tip" : "of the saturation stress";
    char why[96];
    snprintf(why, sizeof why, "cis kinetics: Gamma J = %.3g /s, 1/tau = %.2g /s", gj, in->tau > 0.0 ? 1.0 / in->tau : 0.0);
    if (on_command_line(in, "dt") || in->dt <= need) {
        lce_fmt_put(buf, len, o, "; dt %g s %s (needs <= %.2g s: %s)", in->dt, kept(in->dt > need), need, why);
        if (in->dt > need && w)
            lce_warn_add(w, "dt = %g s is coarse for the cis kinetics (Gamma J = %.3g /s, decay = on): expect "
                            "up to ~%.0e %s (tol = %g); set dt <= %.2g s",
                         in->dt, gj, lce_split_dt_error(in, in->dt, theta_ch), unit, in->tol, need);
    } else {
        out->dt = need;
        lce_fmt_put(buf, len, o, "; dt %g -> %.2g s (%s%s)", in->dt, need, why,
                    in->adapt ? "; the ceiling then follows the kinetics' rate, up to the scene's dt" : "");
    }
    return LCE_OK;
}

/* ---- dynamics: the free vibration's phase ------------------------------------------ */

/* inertia = on: the light's onset (and a start that is not the equilibrium) excites the
 * first bending mode, undamped without damping/eta, for the whole run.  The error on the
 * tip is its phase drift: amplitude A times w1 t_end times the period error, where the
 * trapezoid-family steps (Newmark, generalized-alpha) lengthen a period by (w1 dt)^2/12
 * and the linear elements on a uniform mesh shorten it by SPACE_C/n_s^2 (docs/stability.md:
 * 0.1221 on 32-128 elements, 0.118 at 6).  Opposite signs, but the bound adds them: the
 * budget tol/2, half to the steps and half to the elements (the cheapest split, as the
 * cost goes with n_s/dt).  A, an a-priori bound [L]:
 *   light, per edge (the onset at t = 0; each pulse edge again): the chemical curvature's
 *     rate at t = 0+ (one column under the full J) over w1, and the thermal gradient's
 *     curvature kappa_th0 whole (it sets up in the through-thickness diffusion time, far
 *     below a period), times the lever of the lit part on the tip, ((1-a)^2 - (1-b)^2)/2 L;
 *   release: the arc of tip_angle0 (|tip_angle0|/2 L), the static deflection under gravity
 *     (rho A g L^4/(8 EI) + m_tip g L^3/(3 EI)) and the tip force (F L^3/(3 EI)).
 * Measured (test_accuracy: bend, 0.5 s, n_s = 48, dt = 1e-4 against the quasi-static run):
 * the tip's vibration 4.31e-3 L against A = 4.81e-3 L (the first mode takes 0.89 of v0/w1).
 * The second mode (6.27 w1, 1.4 % of the onset's amplitude, 8 % of a release's) is not
 * counted: its phase error is 39x the first's per step, bend's 2 s and 30 s runs at this
 * choice measure it at ~3e-5 L (docs/accuracy.md), inside the spare half of tol. */
#define SPACE_C 0.1221
#define US_PER_ES 1.6   /* CPU per element-step: bend 30 s at tol's choice, 394 s for 857406 steps of 290 (2.0e4 instructions each, callgrind) */
#define LONG_RUN (10.0 / (US_PER_ES * 1e-6))   /* element-steps of ~10 s */

double lce_split_omega1(const lce_params *p)
{
    const double A = p->w * p->h, EI = p->E * p->w * p->h * p->h * p->h / 12.0, L = p->L;
    return p->bc == LCE_BC_CLAMPED_CLAMPED ? 22.37 * sqrt(EI / (p->rho * A)) / (L * L)
                                           : sqrt(3.0 * EI / (L * L * L * (0.2357 * p->rho * A * L + p->tip_mass)));
}

double lce_split_period_steps(const lce_params *p, double dt)
{
    const double wd = lce_split_omega1(p) * dt;
    return wd * wd / 12.0;
}

double lce_split_period_elements(int n_s) { return SPACE_C / ((double)n_s * n_s); }

/* The release's part of the amplitude [L], and (into *higher, may be NULL) what of it the
 * modes above the first take: the Euler-Bernoulli modes' projections of each static shape
 * on the tip, |modes 2..5| summed: 0.104 for the arc (s^2; 0.079 in the second mode, 0.017
 * in the third), 0.016 under gravity, 0.029 under a tip force (the first: 0.89, 1.01, 0.97). */
static double release(const lce_params *p, double *higher)
{
    const double L = p->L, EI = p->E * p->w * p->h * p->h * p->h / 12.0;
    const double arc = 0.5 * fabs(p->tip_angle0);
    const double grav = fabs(p->gravity) * (p->rho * p->w * p->h * L * L * L / 8.0 + p->tip_mass * L * L / 3.0) / EI;
    const double tip = hypot(p->tip_force_x, p->tip_force_y) * L * L / (3.0 * EI);
    if (higher) *higher = 0.104 * arc + 0.016 * grav + 0.029 * tip;
    return arc + grav + tip;
}

double lce_split_vib_amplitude(const lce_params *p)
{
    const double w1 = lce_split_omega1(p), L = p->L;
    const double lever = 0.5 * ((1.0 - p->lit_from) * (1.0 - p->lit_from) - (1.0 - p->lit_to) * (1.0 - p->lit_to));
    double light = 0.0;
    if (p->J > 0.0) {
        if (p->effects != LCE_FX_THERMAL && p->Gamma > 0.0) {
            double rate = 0.0;
            if (kappa_light_max(p, p->n_z, &rate) < 0.0) return -1.0;
            light += rate * L * lever / w1;
        }
        if (p->effects != LCE_FX_CHEMICAL) light += lce_heat_kappa_th0(p) * L * lever;
    }
    double edges = 1.0;
    if (p->pulse_on > 0.0 && p->pulse_off > 0.0) edges = 2.0 * ceil(p->t_end / (p->pulse_on + p->pulse_off));
    return edges * light + release(p, NULL);
}

int lce_split_vib_applies(const lce_params *p)
{
    return p->inertia && p->tol > 0.0 && p->bc == LCE_BC_CLAMPED_FREE && p->mesh_grade == 1.0 &&
           (p->adapt || on_command_line(p, "adapt"));
}

/* The step and the elements that keep the phase error within tol/2, half each:
 * (w1 dt)^2/12 <= B/2, SPACE_C/n_s^2 <= B/2, B = tol/2 / (A w1 t_end).  dt to two
 * significant digits, rounded down. */
void lce_split_vib_needs(const lce_params *p, double amp, double *dt, int *n_s)
{
    const double share = 0.25 * p->tol / (fmax(amp, 1e-300) * lce_split_omega1(p) * p->t_end);
    double d = sqrt(share / lce_split_period_steps(p, 1.0));
    const double dec = pow(10.0, floor(log10(d)) - 1.0);
    d = floor(d / dec * (1.0 + 1e-12)) * dec;
    *dt = fmax(d, fmax(p->dt_min, 1e-8 * p->t_end));
    const double n = sqrt(SPACE_C / share);
    *n_s = !(n > 1.0) ? 1 : n >= 4096.0 ? 4096 : (int)ceil(n);
}

/* Where lce_split_vib_applies and adapt = on: n_s raised and the dt ceiling lowered to
 * what the phase budget asks for; a value set on the command line is taken (the run's
 * period_warning, split_window.c, says it when coarse).  The run's cost said when long. */
static int choose_vib(const lce_params *in, lce_params *out, lce_warnings *w, char *buf, size_t len, size_t *o)
{
    const double amp = lce_split_vib_amplitude(out);
    if (amp < 0.0) return LCE_ENOMEM;
    double dtn;
    int nsn;
    lce_split_vib_needs(out, amp, &dtn, &nsn);
    const int order = lce_rod_default_order(out);
    turn_parts tp;
    if (turning_parts(out, &tp) < 0) return LCE_ENOMEM;
    const int nsq = ns_needed(out, &tp, order, in->tol);
    if (nsq > nsn) nsn = nsq;
    if ((double)nsn * out->n_z > 4e6) nsn = (int)(4e6 / out->n_z);
    const double f1 = lce_split_omega1(out) / 6.283185307179586;
    lce_fmt_put(buf, len, o, "; vibration ~%.2g L at %.4g Hz over %g s", amp, f1, in->t_end);
    if (on_command_line(in, "n_s") || in->n_s >= nsn)
        lce_fmt_put(buf, len, o, "; n_s %d %s (needs %d)", in->n_s, kept(in->n_s < nsn), nsn);
    else {
        out->n_s = nsn;
        lce_fmt_put(buf, len, o, "; n_s %d -> %d (its share of the phase)", in->n_s, nsn);
        if (order == 2 && in->quad_s == 2 && !on_command_line(in, "quad_s")) {
            out->quad_s = 1;
            lce_fmt_put(buf, len, o, "; quad_s 2 -> 1");
        }
    }
    if (on_command_line(in, "dt") || in->dt <= dtn)
        lce_fmt_put(buf, len, o, "; dt %g s %s (needs <= %.2g s)", in->dt, kept(in->dt > dtn), dtn);
    else {
        out->dt = dtn;
        lce_fmt_put(buf, len, o, "; dt %g -> %.2g s (its share)", in->dt, dtn);
    }
    /* the release's higher modes, whose phase the choice does not count (the onset puts
     * 1.4 % in them, which the spare half of tol holds: docs/accuracy.md), at their whole
     * swing: bend J = 0, tip_angle0 = -0.05 over 1 s at this choice is 1.3e-3 L from the run
     * refined 2x, mostly the third mode (327 Hz), against the 5e-3 said */
    double ah;
    release(out, &ah);
    if (w && 2.0 * ah > 0.5 * in->tol)
        lce_warn_add(w, "inertia = on: the release (tip_angle0, gravity, tip load) puts ~%.1e L into the "
                        "higher bending modes (from %.4g Hz), whose phase tol's choice does not count: expect "
                        "up to ~%.0e L more on the tip (tol = %g)", ah, 6.267 * f1, 2.0 * ah, in->tol);
    /* the cost: element-steps */
    const double es = out->t_end / out->dt * out->n_s;
    if (es > LONG_RUN && w && (out->n_s != in->n_s || out->dt != in->dt))
        lce_warn_add(w, "tol = %g with inertia = on: %.2g steps of %d elements keep the vibration's phase "
                        "(~%.0f s of CPU at ~%.1f us per element-step); the cost goes with 1/tol (tol = %g: "
                        "~%.0f s)", in->tol, out->t_end / out->dt, out->n_s, es * US_PER_ES * 1e-6, US_PER_ES,
                     10.0 * in->tol, es * US_PER_ES * 1e-7);
    return LCE_OK;
}

int lce_split_choose(const lce_params *in, lce_params *out, lce_warnings *w, char *buf, size_t len)
{
    *out = *in;
    size_t o = 0;
    if (len) buf[0] = '\0';
    if (!(in->tol > 0.0)) {
        snprintf(buf, len, "as set (tol = 0)");
        return LCE_OK;
    }
    char why[160];
    double theta_ch = -1.0;   /* the light's part of the turning, once the n_s choice has it */
    /* n_z: the layers the bleaching front and the thermal curvature ask for */
    const int nzn = nz_needed(in, in->tol);
    snprintf(why, sizeof why, "h/d = %.3g", in->h / in->d);
    if (on_command_line(in, "n_z") || in->n_z >= nzn)
        lce_fmt_put(buf, len, &o, "n_z %d %s (needs %d: %s)", in->n_z, kept(in->n_z < nzn), nzn, why);
    else {
        out->n_z = nzn;
        lce_fmt_put(buf, len, &o, "n_z %d -> %d (%s)", in->n_z, nzn, why);
    }
    /* dynamics with adapt = on: n_s and dt from the free vibration's phase */
    if (lce_split_vib_applies(in) && in->adapt) return choose_vib(in, out, w, buf, len, &o);
    /* n_s: quasi-static clamped-free on a uniform mesh, from the method's order */
    if (in->inertia || in->bc != LCE_BC_CLAMPED_FREE || in->mesh_grade != 1.0) {
        lce_fmt_put(buf, len, &o, "; n_s %d %s (no error model: %s)", in->n_s, "kept",
             in->inertia ? "dynamics" : in->bc != LCE_BC_CLAMPED_FREE ? "clamped-clamped" : "graded mesh");
    } else {
        const int order = lce_rod_default_order(out);
        turn_parts tp;
        if (turning_parts(out, &tp) < 0) return LCE_ENOMEM;
        const double th = parts_sum(&tp);
        theta_ch = tp.chem;
        int nsn = ns_needed(out, &tp, order, in->tol);
        if ((double)nsn * out->n_z > 4e6) nsn = (int)(4e6 / out->n_z);
        snprintf(why, sizeof why, "order %d, turning ~%.2g rad%s", order, th,
                 !grazing(out, th) ? "" : out->shadow ? ", grazing light, shadow" : ", grazing light");
        if (on_command_line(in, "n_s") || in->n_s >= nsn) {
            lce_fmt_put(buf, len, &o, "; n_s %d %s (needs %d: %s)", in->n_s, kept(in->n_s < nsn), nsn, why);
            if (in->n_s < nsn && w)
                lce_warn_add(w, "n_s = %d is coarse for the rod's order-%d method under a turning of ~%.2g "
                                "rad: expect ~%.0e L on the tip (tol = %g); set n_s >= %d",
                             in->n_s, order, th, ns_error(out, &tp, in->n_s, order), in->tol, nsn);
        } else {
            out->n_s = nsn;
            lce_fmt_put(buf, len, &o, "; n_s %d -> %d (%s)", in->n_s, nsn, why);
            /* Newton is order 2 with one cross-section per element as with two: one halves
             * the stages' work (bend with gravity, 4.5e-5 L: 257 M instructions at n_s = 27
             * with one, 334 M at 29 with two).  Only together with n_s: a run whose n_s is
             * fixed on the command line keeps its sections too. */
            if (order == 2 && in->quad_s == 2 && !on_command_line(in, "quad_s")) {
                out->quad_s = 1;
                lce_fmt_put(buf, len, &o, "; quad_s 2 -> 1 (Newton: order 2 either way)");
            }
        }
    }
    /* dt: the ceiling the cis update's error model asks for */
    return choose_dt(in, out, w, buf, len, &o, theta_ch);
}
