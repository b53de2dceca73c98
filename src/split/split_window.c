/* split_window.c -- the final window of a dynamic run, for the oscillation metrics.
 *
 * The window is [t_from, t_end], t_from = (1 - metrics_window) t_end.  Every history
 * row that falls in it (output times, light switches, the end) is copied into a
 * recorder (metrics.h) sized here, at alloc, so the time loop allocates nothing:
 *     rows <= floor(W / dt_out) + 2              output rows and the end row
 *           + 2 (floor(W / P) + 2)               light switches, pulse period P
 *           + 2                                  the row at t = 0 (W = t_end), slack
 * with W = t_end - t_from; at most LCE_SPLIT_WINDOW_MAX rows (past that, a warning,
 * and the metrics cover the last rows of the window).  After a complete run the
 * recorder is analyzed once (lce_osc_analyze); lce_split_summary prints the result.
 *
 * A continued run (run --continue) starts at its checkpoint, later than t_from perhaps:
 * the rows before it are in the existing history.tsv, and main_continue.c feeds them
 * through lce_split_window_row before lce_split_run (lce_table_read reads them back
 * exactly, %.17g).  The energy ledger (rod.h: W_light, W_diss) goes in
 * with every row: a constant envelope is free vibration when the light's net work per
 * cycle is below free_tol of the cycle's kinetic energy peak, else a limit cycle.
 */
#include <math.h>

#include "split_impl.h"

#include <math.h>
#include <stdio.h>

#include "lce_alloc.h"

#define LCE_SPLIT_WINDOW_MAX (1L << 20)   /* rows kept: 40 MB of columns */

static double window_bound(const lce_params *p, double W)
{
    double rows = floor(W / p->dt_out) + 2.0;
    if (p->pulse_on > 0.0 && p->pulse_off > 0.0) rows += 2.0 * (floor(W / (p->pulse_on + p->pulse_off)) + 2.0);
    return rows + 2.0;
}

int lce_split_window_alloc(lce_split *s)
{
    const lce_params *p = s->p;
    s->osc_rc = LCE_EARG;
    if (!p->inertia) return LCE_OK; /* quasi-static runs have no oscillation metrics */
    double t_from = (1.0 - p->metrics_window) * p->t_end;
    if (p->metrics_window >= 1.0) t_from = 0.0;
    double W = p->t_end - t_from, want = window_bound(p, W);
    long cap = want < (double)LCE_SPLIT_WINDOW_MAX ? (long)want : LCE_SPLIT_WINDOW_MAX;
    if (want > (double)LCE_SPLIT_WINDOW_MAX)
        lce_warn_add(&s->warn, "metrics_window = %g holds up to %.3g history rows; the oscillation metrics "
                     "use its last %ld (from about t = %.6g s)", p->metrics_window, want, cap,
                     p->t_end - (double)cap * p->dt_out);
    int rc;
    /* a row at t_from to round-off is in (the time loop's own event tolerance) */
    s->win = lce_osc_rec_alloc(cap, t_from - 1e-9 * fmin(p->dt_out, p->dt), 1, &rc);
    return s->win ? LCE_OK : rc;
}

void lce_split_window_free(lce_split *s)
{
    lce_osc_rec_free(s->win);
    s->win = NULL;
}

void lce_split_window_record(lce_split *s)
{
    if (!s->win) return;
    const lce_rod *r = s->rod;
    lce_osc_rec_push(s->win, s->t, r->y[s->n_s], r->E_kin, r->W_light, r->W_diss, r->W_num);
}

/* The period error of the steps taken and of the elements (split_tol.c: the trapezoid-
 * family steps lengthen the first mode's period by (w1 dt)^2/12, so the run's mean is
 * w1^2 sum(dt^3)/(12 t); linear elements on a uniform mesh shorten it by 0.1221/n_s^2),
 * said where it misses the dynamic scenes' frequency target (1e-3, with a factor 2) or,
 * where tol judges the run (lce_split_vib_applies: adapt = on, or set on the command
 * line), where the tip error bound A w1 t (sum) exceeds tol.  The knobs: the frequency
 * target's (each part to a quarter of it), or what tol/2 asks for. */
#define PERIOD_MAX 5e-4
static void period_warning(lce_split *s)
{
    const lce_params *p = s->p;
    const double w1 = lce_split_omega1(p);
    if (!(s->t > 0.0) || !(w1 > 0.0)) return;
    const double pt = lce_split_period_steps(p, sqrt(s->st.dt3_sum / s->t));   /* the steps' mean */
    const double ps = p->mesh_grade == 1.0 ? lce_split_period_elements(s->n_s) : 0.0;
    const double amp = lce_split_vib_applies(p) ? lce_split_vib_amplitude(p) : -1.0;
    const double e = amp >= 0.0 ? amp * w1 * s->t * (pt + ps) : 0.0;
    const int tol_miss = amp >= 0.0 && e > p->tol;
    if (pt + ps <= PERIOD_MAX && !tol_miss) return;
    double dt_ok = sqrt(0.25 * PERIOD_MAX / lce_split_period_steps(p, 1.0)), pt_ok = 0.25 * PERIOD_MAX, ps_ok = pt_ok;
    int ns_ok = (int)ceil(sqrt(lce_split_period_elements(1) / (0.25 * PERIOD_MAX)));
    char tip[160] = "";
    if (amp >= 0.0) {
        lce_split_vib_needs(p, amp, &dt_ok, &ns_ok);
        pt_ok = lce_split_period_steps(p, dt_ok);
        ps_ok = lce_split_period_elements(ns_ok);
        snprintf(tip, sizeof tip, "; free vibration up to ~%.1e L: expect up to ~%.0e L on the tip (tol = %g)", amp,
                 e, p->tol);
    }
    char dt_txt[64] = "", ns_txt[64] = "";
    if (pt > pt_ok) snprintf(dt_txt, sizeof dt_txt, " %sdt <= %.2g s", amp >= 0.0 ? "" : "adapt = off and ", dt_ok);
    if (ps > ps_ok) snprintf(ns_txt, sizeof ns_txt, "%s n_s >= %d", dt_txt[0] ? " and" : "", ns_ok);
    lce_warn_add(&s->warn, "inertia = on: the first bending mode's (%.4g Hz) period is ~%.1e long from the "
                           "steps taken (up to %.3g s), ~%.1e short from the %d elements: ~%.2g rad of phase "
                           "over the run%s; set%s%s%s",
                 w1 / 6.283185307179586, pt, s->st.dt_max_used, ps, s->n_s, w1 * s->t * (pt + ps), tip, dt_txt,
                 ns_txt, amp >= 0.0 ? " (or leave them to tol)" : " (frequency target 1e-3)");
}

void lce_split_window_finish(lce_split *s)
{
    if (!s->win) return;
    period_warning(s);
    lce_osc_opts o;
    lce_osc_defaults(&o, s->p->L);
    /* the model's physical dissipation (used only without the ledger) */
    o.dissipative = s->p->damping > 0.0 || s->p->eta > 0.0;
    /* the discretization's part of the errors: the period error of the steps taken (and
     * of the elements on a uniform mesh), as period_warning; the tip error tol L where
     * tol judges the dynamics (lce_split_vib_applies) */
    if (s->t > 0.0 && lce_split_omega1(s->p) > 0.0)
        o.period_err = lce_split_period_steps(s->p, sqrt(s->st.dt3_sum / s->t)) +
                       (s->p->mesh_grade == 1.0 ? lce_split_period_elements(s->n_s) : 0.0);
    if (lce_split_vib_applies(s->p)) o.amp_err = s->p->tol * s->p->L;
    s->osc_rc = lce_osc_rec_analyze(s->win, &o, &s->osc);
    if (s->osc_rc == LCE_EARG && s->win->n < 2) s->osc_rc = LCE_OK; /* too_few_cycles, said so */
}

int lce_split_window_summary(const lce_split *s, char *buf, size_t len)
{
    if (!s->win || s->osc_rc != LCE_OK) return 0;
    const lce_osc *m = &s->osc;
    return snprintf(buf, len,
                    "osc_state\t%s\nosc_freq_Hz\t%.17g\nosc_freq_err_Hz\t%.3g\nosc_amp_m\t%.17g\n"
                    "osc_amp_err_m\t%.3g\nosc_amp_limit_m\t%.17g\nosc_amp_limit_err_m\t%.3g\n"
                    "osc_settle_s\t%.6g\nosc_envelope_rate_per_s\t%.6g\nosc_swing_m\t%.6g\nosc_mean_m\t%.17g\n"
                    "osc_growth_per_s\t%.17g\nosc_cycles\t%d\nosc_growth_per_cycle\t%.17g\n"
                    "osc_period_cv\t%.17g\nosc_half_range_m\t%.17g\nosc_W_light_cycle_J\t%.17g\n"
                    "osc_W_diss_cycle_J\t%.17g\nosc_W_num_cycle_J\t%.17g\nosc_E_cycle_J\t%.17g\n"
                    "osc_window_s\t%.17g %.17g\n"
                    "osc_window_rows\t%ld%s\nosc_ledger\t%s\n",
                    lce_osc_state_name(m->state), m->freq_Hz, m->freq_err_Hz, m->amp_m, m->amp_err_m,
                    m->amp_limit_m, m->amp_limit_err_m, m->settle_s, m->env_rate_per_s, m->swing_m, m->mean_m,
                    m->growth_per_s,
                    m->cycles, m->growth_per_cycle, m->period_cv, m->half_range_m, m->W_light_cycle,
                    m->W_diss_cycle, m->W_num_cycle, m->E_cycle, m->t_first, m->t_last, s->win->n,
                    s->win->dropped ? " (the window's first rows dropped: see warnings)" : "",
                    s->win->ledger ? "on (W_light, W_diss, W_num of the history)"
                                   : "off (free_vibration = constant envelope without damping)");
}

/* ---- accessors (split.h) ------------------------------------------------------------ */

double lce_split_window_from(const lce_split *s) { return s->win ? s->win->t_from : INFINITY; }

void lce_split_window_row(lce_split *s, double t, double tip_y, double E_kin, double W_light, double W_diss,
                          double W_num)
{
    if (s->win) lce_osc_rec_push(s->win, t, tip_y, E_kin, W_light, W_diss, W_num);
}

int lce_split_metrics(const lce_split *s, lce_osc *m)
{
    if (!s->win || s->osc_rc != LCE_OK) return LCE_EARG;
    *m = s->osc;
    return LCE_OK;
}
