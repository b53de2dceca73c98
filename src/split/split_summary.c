/* split_summary.c -- what a run says of itself: the lines of summary.tsv (the keys, the
 * models and discretization chosen, the statistics, the warnings, a failure) and the
 * advice for a failed run (split.h: lce_split_summary, lce_split_advice). */
#include "split_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "output.h"

int lce_split_summary(const lce_split *s, int status, char *buf, size_t len)
{
    const lce_params *p = s->p;
    size_t o = 0;
    char v[64];
    for (int k = 0; k < lce_params_nkeys(); k++) {
        lce_params_format(p, k, v, sizeof v);
        lce_fmt_put(buf, len, &o, "%s\t%s\n", lce_params_key(k), v);
    }
    lce_fmt_put(buf, len, &o, "status\t%s\n", status == LCE_OK ? "complete" : lce_strerror(status));
    if (p->inertia && p->rho_inf < 1.0)
        lce_fmt_put(buf, len, &o, "model_rod\tgeneralized-alpha rho_inf = %.17g\n", p->rho_inf);
    else
        lce_fmt_put(buf, len, &o, "model_rod\t%s\n", p->inertia ? "newmark-average-acceleration" : "quasi-static");
    lce_fmt_put(buf, len, &o, "rod_method\t%s\n", s->rod->method ? s->rod->method : "?");
    lce_fmt_put(buf, len, &o, "rod_order_S\t%d\n", s->rod->order_S);
    char hm[192] = "off (effects = chemical)";   /* T does not enter eq. (1): nothing dropped */
    if (s->ht) lce_heat_describe(s->ht, hm, sizeof hm);
    lce_fmt_put(buf, len, &o, "model_heat\t%s\n", hm);
    lce_fmt_put(buf, len, &o, "model_decay\t%s\n", p->decay ? "on" : "off");
    if (!p->decay && !p->inertia) {   /* split_decay.c: what decay = on could change, at most */
        double dc, dh, dt;
        double db = lce_split_decay_bound(s, &dc, &dh, &dt);
        lce_fmt_put(buf, len, &o, "decay_off_bound\t%.3e %s (cis %.3e, heat %.3e; target %g)\n", db,
            p->bc == LCE_BC_CLAMPED_CLAMPED ? "of the final stress" : "L", dc, dh, dt);
    }
    lce_fmt_put(buf, len, &o, "model_strain\t%s\n", p->effects == LCE_FX_BOTH ? "chemical+thermal"
                               : p->effects == LCE_FX_CHEMICAL ? "chemical" : "thermal");
    lce_fmt_put(buf, len, &o, "discretization_chosen\ttol = %g: %s\n", p->tol, s->chosen);
    lce_fmt_put(buf, len, &o, "cross_sections\t%d (%d per element + 1 probe)\n", s->n_all, s->nq);
    lce_fmt_put(buf, len, &o, "probe_element\t%d\n", s->probe_e);
    lce_fmt_put(buf, len, &o, "h_first_element\t%.17g\n", s->S[1] - s->S[0]);
    lce_fmt_put(buf, len, &o, "h_last_element\t%.17g\n", s->S[s->n_s] - s->S[s->n_s - 1]);
    lce_fmt_put(buf, len, &o, "t_reached\t%.17g\n", s->t);
    lce_fmt_put(buf, len, &o, "wall_s\t%.9g\n", s->st.wall_s);
    lce_fmt_put(buf, len, &o, "wall_photo_s\t%.9g\n", s->st.t_photo);
    lce_fmt_put(buf, len, &o, "wall_heat_s\t%.9g\n", s->st.t_heat);
    lce_fmt_put(buf, len, &o, "wall_rod_s\t%.9g\n", s->st.t_rod);
    lce_fmt_put(buf, len, &o, "wall_output_s\t%.9g\n", s->st.t_out);
    lce_fmt_put(buf, len, &o, "steps\t%ld\n", s->st.steps);
    lce_fmt_put(buf, len, &o, "rejected_steps\t%ld\n", s->st.rejected_steps);
    lce_fmt_put(buf, len, &o, "rejected_by_error\t%ld\n", s->st.rejected_error);
    lce_fmt_put(buf, len, &o, "rejected_by_solver\t%ld\n", s->st.rejected_solver);
    lce_fmt_put(buf, len, &o, "split_iters\t%ld\n", s->st.split_iters);
    lce_fmt_put(buf, len, &o, "split_iters_max\t%d\n", s->st.split_iters_max);
    lce_fmt_put(buf, len, &o, "rod_calls\t%ld\n", s->st.rod_calls);
    lce_fmt_put(buf, len, &o, "newton_iters\t%ld\n", s->st.newton_iters);
    lce_fmt_put(buf, len, &o, "heat_factorizations\t%ld\n", s->ht ? s->ht->n_factor : 0L);
    lce_fmt_put(buf, len, &o, "band_factorizations\t%ld\n", s->rod->n_factor);
    lce_fmt_put(buf, len, &o, "band_solves\t%ld\n", s->rod->n_solve);
    lce_fmt_put(buf, len, &o, "model_shadow\t%s\n", p->shadow ? "on (light_shade.c)" : "off");
    if (p->shadow) {
        lce_fmt_put(buf, len, &o, "shaded_steps\t%ld\n", s->st.shaded_steps);
        lce_fmt_put(buf, len, &o, "shaded_max\t%.9g\n", s->st.shaded_max);
    }
    lce_fmt_put(buf, len, &o, "dt_min_used\t%.17g\n", s->st.steps ? s->st.dt_min_used : 0.0);
    lce_fmt_put(buf, len, &o, "dt_max_used\t%.17g\n", s->st.dt_max_used);
    lce_fmt_put(buf, len, &o, "warnings\t");
    for (int i = 0; i < s->warn.n; i++) lce_fmt_put(buf, len, &o, "%s%s", i ? " | " : "", s->warn.msg[i]);
    if (s->warn.dropped) lce_fmt_put(buf, len, &o, " | (%d more)", s->warn.dropped);
    lce_fmt_put(buf, len, &o, "%s\n", s->warn.n ? "" : "none");
    if (status == LCE_OK) {
        int m = lce_split_window_summary(s, o < len ? buf + o : NULL, o < len ? len - o : 0);
        if (m > 0) o += (size_t)m;
    }
    if (status != LCE_OK && s->fail_stage) {
        lce_fmt_put(buf, len, &o, "fail_stage\t%s\n", s->fail_stage);
        lce_fmt_put(buf, len, &o, "fail_t\t%.17g\n", s->fail_t);
        lce_fmt_put(buf, len, &o, "fail_residual\t%.17g\n", s->fail_res);
        char adv[320];
        lce_split_advice(s, adv, sizeof adv);
        lce_fmt_put(buf, len, &o, "fail_advice\t%s\n", adv[0] ? adv : "none");
    }
    return o < len ? (int)o : -1;
}

#define TURN_MAX 0.5   /* rad an element may turn by: above it Newton and the light's angle
                        * per element are coarse (oscill at C_ch = 0.1 failed at 1.7 rad on 16
                        * elements and ran on 48) */

int lce_split_advice(const lce_split *s, char *buf, size_t len)
{
    const lce_params *p = s->p;
    const char *st = s->fail_stage;
    if (!st || !strcmp(st, "output") || !strcmp(st, "interrupted")) return snprintf(buf, len, "%s", "");
    if (!strcmp(st, "error control"))
        return snprintf(buf, len, "the error control wanted steps below dt_min = %g s: lower dt_min or "
                        "raise rtol (now %g)", p->dt_min, p->rtol);
    if (strcmp(st, "rod") && strcmp(st, "split iteration"))
        return snprintf(buf, len, "the %s stage gave NaN or Inf: check the inputs it reads (J, h, d, "
                        "k_a, h_c, T_0)", st);
    if (!strcmp(st, "split iteration") && (p->split_max < 5 || p->split_tol < 1e-12))
        return snprintf(buf, len, "the staggered iteration cannot confirm convergence with split_max "
                        "= %d, split_tol = %g: raise them (defaults 30, 1e-6)", p->split_max, p->split_tol);
    double turn = 0.0;   /* the largest turning of an element in the last accepted state */
    for (int e = 0; e < s->n_s; e++) turn = fmax(turn, fabs(s->rod->theta[e + 1] - s->rod->theta[e]));
    if (turn > TURN_MAX) {   /* at most 4 times the elements in one go */
        int need = (int)ceil(s->n_s * fmin(turn / TURN_MAX, 4.0));
        if (p->inertia)
            return snprintf(buf, len, "set n_s >= %d (now %d) and dt <= %g s (now %g): the elements "
                            "turned by up to %.2g rad each (more than %.1f is coarse)", need, s->n_s,
                            0.5 * p->dt, p->dt, turn, TURN_MAX);
        return snprintf(buf, len, "set n_s >= %d (now %d): the elements turned by up to %.2g rad each "
                        "(more than %.1f is coarse)", need, s->n_s, turn, TURN_MAX);
    }
    return snprintf(buf, len, "set dt <= %g s (now %g): the step is too long for the %s from the last "
                    "state", 0.25 * p->dt, p->dt, strcmp(st, "rod") ? "staggered iteration" : "rod's Newton");
}
