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
 * (unless set on the command line): the same order at half the cross-sections. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "heat.h"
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

double lce_split_turning(const lce_params *p)
{
    double th = 0.0;
    if (p->effects != LCE_FX_THERMAL && p->J > 0.0 && p->Gamma > 0.0) {
        const double k = kappa_light_max(p, p->n_z);
        if (k < 0.0) return -1.0;
        th += k * p->L * (p->lit_to - p->lit_from);
    }
    if (p->effects != LCE_FX_CHEMICAL) th += lce_heat_kappa_th0(p) * p->L * (p->lit_to - p->lit_from);
    const double EI = p->E * p->w * p->h * p->h * p->h / 12.0, L = p->L;
    th += fabs(p->gravity) * (p->rho * p->w * p->h * L * L * L / 6.0 + p->tip_mass * L * L / 2.0) / EI;
    th += hypot(p->tip_force_x, p->tip_force_y) * L * L / (2.0 * EI);
    return th + fabs(p->tip_angle0);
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

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static void note(char *buf, size_t len, size_t *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf + *o, *o < len ? len - *o : 0, fmt, ap);
    va_end(ap);
    if (n > 0) *o += (size_t)n;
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
    /* n_z: the layers the bleaching front and the thermal curvature ask for */
    const int nzn = nz_needed(in, in->tol);
    snprintf(why, sizeof why, "h/d = %.3g", in->h / in->d);
    if (on_command_line(in, "n_z") || in->n_z >= nzn)
        note(buf, len, &o, "n_z %d as set (needs %d: %s)", in->n_z, nzn, why);
    else {
        out->n_z = nzn;
        note(buf, len, &o, "n_z %d -> %d (%s)", in->n_z, nzn, why);
    }
    /* n_s: quasi-static clamped-free on a uniform mesh, from the method's order */
    if (in->inertia || in->bc != LCE_BC_CLAMPED_FREE || in->mesh_grade != 1.0) {
        note(buf, len, &o, "; n_s %d as set (no error model: %s)", in->n_s,
             in->inertia ? "dynamics" : in->bc != LCE_BC_CLAMPED_FREE ? "clamped-clamped" : "graded mesh");
    } else {
        const int order = lce_rod_default_order(out);
        const double th = lce_split_turning(out);
        if (th < 0.0) return LCE_ENOMEM;
        int nsn = ns_needed(th, order, in->tol);
        if ((double)nsn * out->n_z > 4e6) nsn = (int)(4e6 / out->n_z);
        snprintf(why, sizeof why, "order %d, turning ~%.2g rad", order, th);
        if (on_command_line(in, "n_s") || in->n_s >= nsn) {
            note(buf, len, &o, "; n_s %d as set (needs %d: %s)", in->n_s, nsn, why);
            if (in->n_s < nsn && w)
                lce_warn_add(w, "n_s = %d is coarse for the rod's order-%d method under a turning of ~%.2g "
                                "rad: expect ~%.0e L on the tip (tol = %g); set n_s >= %d",
                             in->n_s, order, th, lce_split_ns_error(in->n_s, order, th), in->tol, nsn);
        } else {
            out->n_s = nsn;
            note(buf, len, &o, "; n_s %d -> %d (%s)", in->n_s, nsn, why);
            /* Newton is order 2 with one cross-section per element as with two: one halves
             * the stages' work (bend with gravity, 4.5e-5 L: 257 M instructions at n_s = 27
             * with one, 334 M at 29 with two).  Only together with n_s: a run whose n_s is
             * fixed on the command line keeps its sections too. */
            if (order == 2 && in->quad_s == 2 && !on_command_line(in, "quad_s")) {
                out->quad_s = 1;
                note(buf, len, &o, "; quad_s 2 -> 1 (Newton: order 2 either way)");
            }
        }
    }
    return LCE_OK;
}
