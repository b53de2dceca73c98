/* split_state.c -- the coupled solver's state as named arrays (lce_state.h), for
 * checkpoints: the split's own (accepted angles, the first guess's and the error
 * estimator's histories, the split iteration's last values, counters, the time loop's
 * state) and every stage's.  The checkpoint writer and reader are in checkpoint.c. */
#include "split_impl.h"

void lce_split_state(lce_split *s, lce_state *st)
{
    const size_t na = (size_t)s->n_all, n = (size_t)s->n_s, ncs = (size_t)s->n_cs, ny = (size_t)s->ny;
    lce_state_init(st);
    LCE_STATE_D(st, "split.t", &s->t, 1);
    LCE_STATE_D(st, "split.dt_prev", &s->dt_prev, 1);
    LCE_STATE_I(st, "split.have_prev", &s->have_prev, 1);
    LCE_STATE_D(st, "split.theta0", s->theta0, na);
    LCE_STATE_D(st, "split.theta1", s->theta1, na);
    LCE_STATE_D(st, "split.th_new", s->th_new, na);
    LCE_STATE_D(st, "split.theta_prev", s->theta_prev, na);
    LCE_STATE_D(st, "split.Js0", s->Js0, na);
    LCE_STATE_D(st, "split.Js1", s->Js1, na);
    LCE_STATE_C(st, "split.face0", s->face0, na);
    LCE_STATE_C(st, "split.face1", s->face1, na);
    LCE_STATE_D(st, "split.eps_cs", s->eps_cs, na);
    LCE_STATE_D(st, "split.kap_cs", s->kap_cs, na);
    LCE_STATE_D(st, "split.lam_it", s->lam_it, n);
    LCE_STATE_D(st, "split.kap_it", s->kap_it, n);
    LCE_STATE_D(st, "split.kin_prev", s->kin_prev, ncs);
    LCE_STATE_D(st, "split.ein_prev", s->ein_prev, ncs);
    LCE_STATE_D(st, "split.y_new", s->y_new, ny);
    LCE_STATE_D(st, "split.y_hist", s->y_hist, 3 * ny);
    LCE_STATE_D(st, "split.t_hist", s->t_hist, 3);
    LCE_STATE_I(st, "split.n_hist", &s->n_hist, 1);
    LCE_STATE_D(st, "split.a_old", s->a_old, 2 * (n + 1));
    LCE_STATE_I(st, "split.last_split_iters", &s->last_split_iters, 1);
    /* counters of summary.tsv: a continued run reports the whole run */
    LCE_STATE_L(st, "split.steps", &s->st.steps, 1);
    LCE_STATE_L(st, "split.rejected_steps", &s->st.rejected_steps, 1);
    LCE_STATE_L(st, "split.split_iters", &s->st.split_iters, 1);
    LCE_STATE_L(st, "split.newton_iters", &s->st.newton_iters, 1);
    LCE_STATE_L(st, "split.rod_calls", &s->st.rod_calls, 1);
    LCE_STATE_L(st, "split.rejected_error", &s->st.rejected_error, 1);
    LCE_STATE_L(st, "split.rejected_solver", &s->st.rejected_solver, 1);
    LCE_STATE_I(st, "split.split_iters_max", &s->st.split_iters_max, 1);
    LCE_STATE_D(st, "split.dt_min_used", &s->st.dt_min_used, 1);
    LCE_STATE_D(st, "split.dt_max_used", &s->st.dt_max_used, 1);
    LCE_STATE_D(st, "split.dt3_sum", &s->st.dt3_sum, 1);
    LCE_STATE_D(st, "split.wall_s", &s->st.wall_s, 1);
    LCE_STATE_L(st, "split.shaded_steps", &s->st.shaded_steps, 1);
    LCE_STATE_D(st, "split.shaded_max", &s->st.shaded_max, 1);
    /* the time loop */
    LCE_STATE_I(st, "loop.restart", &s->ctl.restart, 1);
    LCE_STATE_D(st, "loop.dt_try", &s->ctl.dt_try, 1);
    LCE_STATE_D(st, "loop.dt_ceil", &s->dt_ceil, 1);
    LCE_STATE_D(st, "loop.t_out", &s->ctl.t_out, 1);
    LCE_STATE_D(st, "loop.t_shape", &s->ctl.t_shape, 1);
    LCE_STATE_D(st, "loop.t_sw", &s->ctl.t_sw, 1);
    LCE_STATE_L(st, "loop.k_out", &s->ctl.k_out, 1);
    LCE_STATE_L(st, "loop.k_shape", &s->ctl.k_shape, 1);
    /* the stages */
    lce_photo_state(s->ph, st);
    if (s->ht) lce_heat_state(s->ht, st);
    lce_rod_state(s->rod, st);
    if (s->shd) lce_split_shade_state(s, st);
    lce_split_decay_state(s, st);
}
