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
 * where the variant needs it, a dt set on the command line is taken (a warning if coarse). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "heat.h"
#include "output.h"
#include "photochem.h"
#include "rod.h"
#include "split_impl.h"

/* Measured (bend, n_z = 32, dt = 0.0125 so the n_s error dominates, against the full
 * model; docs/accuracy.md): e n_s^2 / Theta for Newton (gravity = 9.81: 0.039 at
 * Theta = 1.52 rad), e n_s^4 / Theta for the order-4 closed form (n_s = 2, 3, 4: 2.6e-3,
 * 2.7e-3, 2.8e-3 at Theta = 1.2 rad; order 3.9). */
#define K2 0.027
#define K4 0.0023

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

/* The largest |spontaneous curvature| (chemical part) of one column under the full J over
 * t_end: steps growing geometrically from 1e-6 t_end (with decay = off n_c depends on the
 * fluence only, and the update is exact for any step).  One allocation, freed here. */
static double kappa_light_max(const lce_params *p, int n_z)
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
        t += dt;
        dt *= 1.05;
    }
    lce_photo_free(ph);
    return km;
}

/* The turning bound, and its chemical part (the light's spontaneous curvature) into *chem. */
static double turning(const lce_params *p, double *chem)
{
    double th = 0.0;
    *chem = 0.0;
    if (p->effects != LCE_FX_THERMAL && p->J > 0.0 && p->Gamma > 0.0) {
        const double k = kappa_light_max(p, p->n_z);
        if (k < 0.0) return -1.0;
        th += *chem = k * p->L * (p->lit_to - p->lit_from);
    }
    if (p->effects != LCE_FX_CHEMICAL) th += lce_heat_kappa_th0(p) * p->L * (p->lit_to - p->lit_from);
    const double EI = p->E * p->w * p->h * p->h * p->h / 12.0, L = p->L;
    th += fabs(p->gravity) * (p->rho * p->w * p->h * L * L * L / 6.0 + p->tip_mass * L * L / 2.0) / EI;
    th += hypot(p->tip_force_x, p->tip_force_y) * L * L / (2.0 * EI);
    return th + fabs(p->tip_angle0);
}

double lce_split_turning(const lce_params *p)
{
    double chem;
    return turning(p, &chem);
}

/* The n_s the tip error model asks for: e = K_p Theta / n^p <= tol/2. */
static int ns_needed(double theta, int order, double tol)
{
    const double k = order >= 4 ? K4 : K2;
    double n = pow(2.0 * k * theta / tol, 1.0 / (order >= 4 ? 4 : 2));
    return !(n > 1.0) ? 1 : n >= 4096.0 ? 4096 : (int)ceil(n);
}

double lce_split_ns_error(int n_s, int order, double theta)
{
    return (order >= 4 ? K4 : K2) * theta / pow((double)n_s, order >= 4 ? 4 : 2);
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
    if (!p->decay || p->inertia || p->effects == LCE_FX_THERMAL || !(p->J > 0.0) || !(p->Gamma > 0.0))
        return 0.0;
    const double gj = p->Gamma * p->J;
    return gj * (gj + (p->tau > 0.0 ? 1.0 / p->tau : 0.0));
}

double lce_split_dt_error(const lce_params *p, double dt, double theta_ch)
{
    const double k = p->bc == LCE_BC_CLAMPED_FREE ? KT_TIP * theta_ch : KT_STRESS;
    return k * dt * dt * kinetic_rate2(p);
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

/* The step from tol (quasi-static only: dynamic runs keep their dt); theta_ch < 0: not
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
        lce_fmt_put(buf, len, o, "; dt %g s as set (needs <= %.2g s: %s)", in->dt, need, why);
        if (in->dt > need && w)
            lce_warn_add(w, "dt = %g s is coarse for the cis kinetics (Gamma J = %.3g /s, decay = on): expect "
                            "up to ~%.0e %s (tol = %g); set dt <= %.2g s",
                         in->dt, gj, lce_split_dt_error(in, in->dt, theta_ch), unit, in->tol, need);
    } else {
        out->dt = need;
        lce_fmt_put(buf, len, o, "; dt %g -> %.2g s (%s)", in->dt, need, why);
    }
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
        lce_fmt_put(buf, len, &o, "n_z %d as set (needs %d: %s)", in->n_z, nzn, why);
    else {
        out->n_z = nzn;
        lce_fmt_put(buf, len, &o, "n_z %d -> %d (%s)", in->n_z, nzn, why);
    }
    /* n_s: quasi-static clamped-free on a uniform mesh, from the method's order */
    if (in->inertia || in->bc != LCE_BC_CLAMPED_FREE || in->mesh_grade != 1.0) {
        lce_fmt_put(buf, len, &o, "; n_s %d as set (no error model: %s)", in->n_s,
             in->inertia ? "dynamics" : in->bc != LCE_BC_CLAMPED_FREE ? "clamped-clamped" : "graded mesh");
    } else {
        const int order = lce_rod_default_order(out);
        const double th = turning(out, &theta_ch);
        if (th < 0.0) return LCE_ENOMEM;
        int nsn = ns_needed(th, order, in->tol);
        if ((double)nsn * out->n_z > 4e6) nsn = (int)(4e6 / out->n_z);
        snprintf(why, sizeof why, "order %d, turning ~%.2g rad", order, th);
        if (on_command_line(in, "n_s") || in->n_s >= nsn) {
            lce_fmt_put(buf, len, &o, "; n_s %d as set (needs %d: %s)", in->n_s, nsn, why);
            if (in->n_s < nsn && w)
                lce_warn_add(w, "n_s = %d is coarse for the rod's order-%d method under a turning of ~%.2g "
                                "rad: expect ~%.0e L on the tip (tol = %g); set n_s >= %d",
                             in->n_s, order, th, lce_split_ns_error(in->n_s, order, th), in->tol, nsn);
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
