/* cycle.c -- the periodic orbit by shooting (cycle.h; method and checks: docs/cycle.md):
 * the solver's state as the unknown, the period map of N program steps dt = T/N, the
 * start by a short time run, Newton-Krylov on (x, T) with the phase condition, the orbit
 * over one period.  The Krylov and Arnoldi parts: cycle_krylov.c. */
#include "cycle_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lce_alloc.h"
#include "lce_error.h"
#include "lce_state.h"
#include "split.h"
#include "stability.h"

#define TWO_PI 6.28318530717958647692
#define ALT_MAX 0.1   /* a primary component alternating by more than this of its change over half a period is carried */

void lce_cycle_defaults(lce_cycle_opts *o)
{
    memset(o, 0, sizeof *o);
    o->t_warm = 1.0;
    o->tol = 1e-6;
    o->newton_max = 40;
    o->krylov_max = 60;
    o->arnoldi = 20;
    o->fd_eps = 1e-5;
    o->amp_min = 0.0;
}

int lce_cycle_applies(const lce_params *p, char *err, size_t errlen)
{
    const int lit = p->J > 0.0 && p->lit_to > p->lit_from;
    if (!p->inertia)
        return lce_params_key_error(p, "inertia", err, errlen,
                                    "cycle: the quasi-static model (inertia = off) has no inertia and "
                                    "no oscillation; set inertia = on");
    if (!lit)
        return lce_params_key_error(p, "J", err, errlen,
                                    "cycle: no light on the beam (J = 0 or lit_to <= lit_from): nothing "
                                    "drives a cycle; set J > 0");
    if (p->pulse_on > 0.0 && p->pulse_off > 0.0)
        return lce_params_key_error(p, "pulse_off", err, errlen,
                                    "cycle: pulsed light is not steady, the period map needs steady "
                                    "light; set pulse_off = 0");
    if (!p->decay && p->Gamma > 0.0)
        return lce_params_key_error(p, "decay", err, errlen,
                                    "cycle: with decay = off n_c only grows under light until the beam "
                                    "is fully bleached: no periodic orbit; set decay = on (and tau)");
    if (p->effects != LCE_FX_CHEMICAL && !(p->h_c > 0.0))
        return lce_params_key_error(p, "h_c", err, errlen,
                                    "cycle: with h_c = 0 no heat leaves the beam and T grows without "
                                    "bound: no periodic orbit; set h_c > 0");
    if (p->adapt)
        return lce_params_key_error(p, "adapt", err, errlen,
                                    "cycle: the period map takes N fixed steps dt = T/N; set adapt = off "
                                    "(dt is then the step it starts from)");
    return LCE_OK;
}

/* ---- the state ---------------------------------------------------------------- */

/* Doubles of the state list that are not unknowns: clocks and step sizes (set from dt),
 * counters, the ledger's running sums, diagnostics (Newton's last residual), the bound of
 * decay = off. */
static int not_unknown(const char *name)
{
    static const char *const skip[] = {"split.t", "split.dt_prev", "split.t_hist", "split.dt_min_used",
                                       "split.dt_max_used", "split.dt3_sum", "split.wall_s",
                                       "split.shaded_max", "rod.E_kin", "rod.E_el", "rod.E_grav",
                                       "rod.residual", "rod.res_hist", "rod.W_light", "rod.W_diss",
                                       "rod.W_num", "rod.hh1", "rod.hh2", "rod.dt_cur", "rod.R",
                                       "rod.rn_u"};
    /* the rod's cached Jacobian and factorization and its ledger's sums: a stale LU changes
     * Newton's iterates within its tolerance only, the sums grow without bound */
    if (!strncmp(name, "loop.", 5) || !strncmp(name, "decay.", 6) || !strncmp(name, "rod.J.", 6) ||
        !strncmp(name, "rod.ledger", 10))
        return 1;
    for (size_t k = 0; k < sizeof skip / sizeof *skip; k++)
        if (!strcmp(name, skip[k])) return 1;
    return 0;
}

/* The state list of s, checked against the layout recorded at alloc. */
static int state_of(const lce_cycle *c, lce_split *s, lce_state *st)
{
    lce_split_state(s, st);
    if (st->overflow || st->n != c->ne) return LCE_EARG;
    for (int k = 0; k < st->n; k++)
        if (st->v[k].n * lce_state_size(st->v[k].type) != c->len[k]) return LCE_EARG;
    return LCE_OK;
}

int cyc_save(const lce_cycle *c, lce_split *s, unsigned char *buf)
{
    lce_state st;
    int rc = state_of(c, s, &st);
    if (rc != LCE_OK) return rc;
    for (int k = 0; k < st.n; k++) memcpy(buf + c->off[k], st.v[k].ptr, c->len[k]);
    return LCE_OK;
}

int cyc_restore(const lce_cycle *c, lce_split *s, const unsigned char *buf)
{
    lce_state st;
    int rc = state_of(c, s, &st);
    if (rc != LCE_OK) return rc;
    for (int k = 0; k < st.n; k++) memcpy(st.v[k].ptr, buf + c->off[k], c->len[k]);
    return LCE_OK;
}

/* unknown j of the template-shaped buffer */
static inline double *unk(const lce_cycle *c, unsigned char *buf, int j)
{
    return (double *)(void *)(buf + c->uoff[j]);
}

void cyc_get(const lce_cycle *c, unsigned char *buf, double *z)
{
    for (int j = 0; j < c->n; j++) z[j] = *unk(c, buf, j) / c->scale[j];
}

static void put(const lce_cycle *c, unsigned char *buf, const double *z)
{
    for (int j = 0; j < c->n; j++) *unk(c, buf, j) = z[j] * c->scale[j];
}

/* The step sizes the state carries, set to this map's dt (the predictors' ratios). */
static void set_dt(lce_split *s, double dt)
{
    lce_state st;
    lce_split_state(s, &st);
    const char *names[] = {"split.dt_prev", "rod.hh1", "rod.hh2", "rod.dt_cur"};
    for (int k = 0; k < 4; k++) {
        lce_state_var *v = lce_state_find(&st, names[k]);
        if (v && v->type == LCE_STATE_DOUBLE && v->n == 1) *(double *)v->ptr = dt;
    }
}

static void tip_of(const lce_split *s, double *y, double *x, double *Wl, double *Wd)
{
    double v[CYC_NHIST];
    lce_split_history_values(s, 0.0, v);
    *y = v[2];
    if (x) *x = v[1];
    if (Wl) *Wl = v[17];
    if (Wd) *Wd = v[18];
}

int cyc_map_on(lce_cycle *c, lce_split *s, const double *z, double T, double *Pz, double *z1, double *tip,
               int periods)
{
    const double dt = T / c->N;
    if (!(dt > 0.0) || !isfinite(dt)) return LCE_ENAN;
    memcpy(c->buf, c->tpl, c->tot);
    put(c, c->buf, z);
    int rc = cyc_restore(c, s, c->buf);
    if (rc != LCE_OK) return rc;
    set_dt(s, dt);
    c->maps += periods;
    for (int k = 0; k < periods * c->N; k++) {
        rc = lce_split_step(s, dt, 0);
        if (rc != LCE_OK) return rc;
        lce_split_accept(s, dt);
        if (tip) tip_of(s, &tip[k], NULL, NULL, NULL);
        if (k == 0 && z1) {
            if ((rc = cyc_save(c, s, c->buf)) != LCE_OK) return rc;
            cyc_get(c, c->buf, z1);
        }
    }
    if (Pz) {
        if ((rc = cyc_save(c, s, c->buf)) != LCE_OK) return rc;
        cyc_get(c, c->buf, Pz);
        for (int j = 0; j < c->n; j++)
            if (!isfinite(Pz[j])) return LCE_ENAN;
    }
    return LCE_OK;
}

/* ---- life cycle ----------------------------------------------------------------- */

void lce_cycle_free(lce_cycle *c)
{
    if (!c) return;
    lce_split_free(c->s);
    double *a[] = {c->scale, c->z, c->z0, c->c0, c->Pz, c->r, c->b, c->w, c->t1, c->t2, c->kv, c->kh,
                   c->zbest};
    for (size_t k = 0; k < sizeof a / sizeof *a; k++) lce_free(a[k]);
    lce_free(c->off);
    lce_free(c->len);
    lce_free(c->uoff);
    lce_free(c->tpl);
    lce_free(c->buf);
    lce_free(c->buf2);
    lce_free(c->buf3);
    lce_free(c->buf4);
    lce_free(c->buf5);
    lce_free(c->buf6);
    lce_free(c->foff);
    lce_free(c->fscale);
    lce_free(c->cmask);
    lce_free(c);
}

lce_cycle *lce_cycle_alloc(const lce_params *p, const lce_cycle_opts *o, int *rc)
{
    int why = LCE_ENOMEM;
    if (rc) *rc = why;
    lce_cycle *c = lce_calloc(1, sizeof *c);
    if (!c) return NULL;
    c->p = p;
    if (o) c->o = *o;
    else lce_cycle_defaults(&c->o);
    if (!(c->s = lce_split_alloc(p, &why))) goto fail;
    why = LCE_ENOMEM;
    lce_state st;
    lce_split_state(c->s, &st);
    if (st.overflow) { why = LCE_EARG; goto fail; }
    c->ne = st.n;
    if (!(c->off = lce_calloc((size_t)st.n, sizeof *c->off)) || !(c->len = lce_calloc((size_t)st.n, sizeof *c->len)))
        goto fail;
    size_t tot = 0, nd = 0;
    for (int k = 0; k < st.n; k++) {
        c->off[k] = tot;
        c->len[k] = st.v[k].n * lce_state_size(st.v[k].type);
        tot += (c->len[k] + 7) / 8 * 8;
        if (st.v[k].type == LCE_STATE_DOUBLE) nd += st.v[k].n;
    }
    c->tot = tot;
    c->nmax = (int)nd;
    const size_t nb = (size_t)nd + 2, m = (size_t)(c->o.krylov_max > c->o.arnoldi ? c->o.krylov_max : c->o.arnoldi) + 2;
    if (!(c->tpl = lce_calloc(tot, 1)) || !(c->buf = lce_calloc(tot, 1)) || !(c->buf2 = lce_calloc(tot, 1)) ||
        !(c->buf3 = lce_calloc(tot, 1)) || !(c->buf4 = lce_calloc(tot, 1)) ||
        !(c->buf5 = lce_calloc(tot, 1)) || !(c->buf6 = lce_calloc(tot, 1)) ||

        !(c->foff = lce_calloc(nd, sizeof *c->foff)) || !(c->fscale = lce_calloc(nd, sizeof(double))) || !(c->cmask = lce_calloc(tot / 8 + 1, 1)) ||
        !(c->uoff = lce_calloc(nd, sizeof *c->uoff)) || !(c->scale = lce_calloc(nd, sizeof(double))) ||
        !(c->z = lce_calloc(nb, sizeof(double))) || !(c->z0 = lce_calloc(nb, sizeof(double))) ||
        !(c->c0 = lce_calloc(nb, sizeof(double))) || !(c->Pz = lce_calloc(nb, sizeof(double))) ||
        !(c->r = lce_calloc(nb, sizeof(double))) || !(c->b = lce_calloc(nb, sizeof(double))) ||
        !(c->w = lce_calloc(nb, sizeof(double))) || !(c->t1 = lce_calloc(nb, sizeof(double))) ||
        !(c->t2 = lce_calloc(nb, sizeof(double))) || !(c->zbest = lce_calloc(nb, sizeof(double))) ||
        !(c->kv = lce_calloc(nb * m, sizeof(double))) || !(c->kh = lce_calloc(2 * (m + 2) * (m + 2) + 8 * (m + 2), sizeof(double))))
        goto fail;
    c->km = (int)m - 2;
    c->ringing = lce_split_params(c->s)->rho_inf >= 1.0;
    c->tip_amp = NAN;
    if (rc) *rc = LCE_OK;
    return c;
fail:
    lce_cycle_free(c);
    if (rc) *rc = why;
    return NULL;
}

/* The primary state: what the next step starts from -- the rod's accepted
 * configuration and velocities, n_c, the temperatures.  The rest of the state list is
 * made from it by the step (angles, light, strain moments, forces, accelerations,
 * predictor histories, iterates). */
static int primary(const char *name)
{
    return !strcmp(name, "rod.u_acc") || !strcmp(name, "rod.v_acc") || !strcmp(name, "photo.nc0") ||
           !strcmp(name, "heat.T_n");
}

/* The unknowns: every component of a primary array that differs between the saved
 * states a and b (half a period apart), scaled by the array's largest magnitude.  Every
 * other double of the list (but the excluded ones) is carried: each Newton step's maps
 * start from its values at the end of the last period from the current iterate (Picard
 * on what the step makes from the primary state, Newton on the primary state; at the
 * fixed point both are the orbit's).  An array that alternates from step to step (q2,
 * q1, b: the last three steps; second difference above half the first) carries the
 * neutral period-2 ringing of the energy-conserving step (accelerations, angular
 * velocities, strain rates and the forces made from them): it is carried as the mean of
 * its values at the start and end of the last period, the ringing's factor -1 a period
 * (N odd) making that its fixed point (docs/cycle.md). */
static void choose_unknowns(lce_cycle *c, const unsigned char *a, const unsigned char *q3, const unsigned char *q2,
                            const unsigned char *q1, const unsigned char *b)
{
    lce_state st;
    lce_split_state(c->s, &st);
    c->n = 0;
    c->nf = 0;
    c->n_carried = 0;
    memset(c->cmask, 0, c->tot / 8 + 1);
    for (int k = 0; k < st.n; k++) {
        const lce_state_var *v = &st.v[k];
        if (v->type != LCE_STATE_DOUBLE || not_unknown(v->name)) continue;
        const double *va = (const double *)(const void *)(a + c->off[k]);
        const double *vb = (const double *)(const void *)(b + c->off[k]);
        const double *w2 = (const double *)(const void *)(q2 + c->off[k]);
        const double *w1 = (const double *)(const void *)(q1 + c->off[k]);
        const double *w3 = (const double *)(const void *)(q3 + c->off[k]);
        double big = 0.0, d1 = 0.0, d2 = 0.0;
        for (size_t i = 0; i < v->n; i++) {
            big = fmax(big, fmax(fabs(va[i]), fabs(vb[i])));
            d1 = fmax(d1, fabs(vb[i] - w1[i]));
            d2 = fmax(d2, fabs(vb[i] - 2.0 * w1[i] + w2[i]));
        }
        if (!(big > 0.0) || !isfinite(big)) continue;
        if (!primary(v->name)) {
            memset(c->cmask + c->off[k] / sizeof(double), d2 > 0.5 * d1 ? 2 : 1, v->n);
            c->n_carried += (int)v->n;
            for (size_t i = 0; i < v->n; i++) {
                c->foff[c->nf] = c->off[k] + i * sizeof(double);
                c->fscale[c->nf++] = big;
            }
            continue;
        }
        for (size_t i = 0; i < v->n; i++) {
            if (va[i] == vb[i]) continue;
            /* the alternating part's amplitude (third difference / 8) against the
             * component's change over the half period */
            const double alt = fabs(vb[i] - 3.0 * w1[i] + 3.0 * w2[i] - w3[i]) / 8.0;
            if (alt > ALT_MAX * fabs(vb[i] - va[i])) {
                c->cmask[c->off[k] / sizeof(double) + i] = 2;
                c->n_carried++;
                c->foff[c->nf] = c->off[k] + i * sizeof(double);
                c->fscale[c->nf++] = big;
                continue;
            }
            c->uoff[c->n] = c->off[k] + i * sizeof(double);
            c->scale[c->n] = big;
            c->n++;
            c->foff[c->nf] = c->off[k] + i * sizeof(double);
            c->fscale[c->nf++] = big;
        }
    }
}

void cyc_carry(lce_cycle *c)
{
    double *t = (double *)(void *)c->tpl;
    const double *e = (const double *)(const void *)c->buf;
    for (size_t i = 0; i < c->tot / sizeof(double); i++)
        if (c->cmask[i] == 1) t[i] = e[i];
        else if (c->cmask[i] == 2) t[i] = 0.5 * (t[i] + e[i]);
}

/* Upward crossings of the mean of tip[0..n-1] (step dt): the period from the last ones
 * (up to 4 periods averaged), and the half range over the last period.  0 when fewer
 * than two crossings. */
static int measure(const double *tip, int n, double dt, double *T, double *amp)
{
    double lo = INFINITY, hi = -INFINITY, mean = 0.0;
    int from = n / 2;
    for (int k = from; k < n; k++) {
        lo = fmin(lo, tip[k]);
        hi = fmax(hi, tip[k]);
        mean += tip[k];
    }
    mean /= (n - from);
    *amp = 0.5 * (hi - lo);
    double cr[8];
    int nc = 0;
    for (int k = n - 1; k > from && nc < 6; k--)
        if (tip[k - 1] < mean && tip[k] >= mean) cr[nc++] = dt * (k - 1 + (mean - tip[k - 1]) / (tip[k] - tip[k - 1]));
    if (nc < 2) return 0;
    *T = (cr[0] - cr[nc - 1]) / (nc - 1);
    return 1;
}

static int finish_start(lce_cycle *c, const unsigned char *a, char *err, size_t errlen)
{
    int rc = cyc_save(c, c->s, c->tpl);
    if (rc != LCE_OK) return rc;
    choose_unknowns(c, a, c->buf5, c->buf3, c->buf4, c->tpl);
    if (c->n == 0) {
        lce_errmsg(err, errlen, "cycle: the start does not move (no state changes over a period)");
        return LCE_ENEWTON;
    }
    cyc_get(c, c->tpl, c->z);
    memcpy(c->z0, c->z, (size_t)c->n * sizeof(double));
    c->have_start = 1;
    return LCE_OK;
}

static int fail_msg(lce_split *s, int rc, char *err, size_t errlen)
{
    const char *stage = NULL;
    double t = NAN;
    lce_split_failure(s, &stage, &t, NULL);
    lce_errmsg(err, errlen, "cycle: the %s failed at t = %.6g s (%s)", stage ? stage : "state", t, lce_strerror(rc));
    return rc;
}

/* N: the given count, or the odd number nearest T0/dt.  Odd because the energy-conserving
 * step (rho_inf = 1) carries a neutral period-2 ringing of the accelerations (split.c):
 * its per-step factor -1 is a multiplier +1 of an even N, which would make every ringing
 * amplitude a fixed point (a singular Newton matrix), and -1 of an odd N (the periodic
 * orbit then has none: M - I = -2 there). */
static int steps_of(const lce_cycle *c, double T0, double dt)
{
    if (c->o.n_steps > 0) return c->o.n_steps;
    int N = 2 * (int)lround(0.5 * (T0 / dt - 1.0)) + 1;
    return N < 9 ? 9 : N;
}

int lce_cycle_warm(lce_cycle *c, double omega0, char *err, size_t errlen)
{
    const lce_params *p = lce_split_params(c->s);
    double T0 = TWO_PI / (omega0 > 0.0 ? omega0 : lce_split_omega1(p));
    c->N = steps_of(c, T0, p->dt);
    double dt = T0 / c->N;
    int nw = (int)ceil(c->o.t_warm / dt);
    if (nw < 3 * c->N) nw = 3 * c->N;
    double *tip = lce_calloc((size_t)nw, sizeof(double));
    if (!tip) return LCE_ENOMEM;
    int rc = LCE_OK;
    for (int k = 0; k < nw && rc == LCE_OK; k++) {
        rc = lce_split_step(c->s, dt, k == 0);
        if (rc != LCE_OK) break;
        lce_split_accept(c->s, dt);
        tip_of(c->s, &tip[k], NULL, NULL, NULL);
        if (k == nw - 1 - c->N / 2) rc = cyc_save(c, c->s, c->buf2);
        if (k == nw - 4) rc = cyc_save(c, c->s, c->buf5);
        if (k == nw - 3) rc = cyc_save(c, c->s, c->buf3);
        if (k == nw - 2) rc = cyc_save(c, c->s, c->buf4);
    }
    if (rc != LCE_OK) {
        lce_free(tip);
        return fail_msg(c->s, rc, err, errlen);
    }
    double T = T0, amp = 0.0;
    if (measure(tip, nw, dt, &T, &amp) && fabs(T - T0) < 0.3 * T0) T0 = T;
    lce_free(tip);
    c->T = T0;
    c->amp_start = amp;
    c->t_warm = nw * dt;
    return finish_start(c, c->buf2, err, errlen);
}

int lce_cycle_start_state(lce_cycle *c, double omega0, int (*restore)(void *ctx, lce_state *st), void *ctx,
                          char *err, size_t errlen)
{
    lce_state st;
    lce_split_state(c->s, &st);
    int rc = restore(ctx, &st);
    if (rc != LCE_OK) {
        lce_errmsg(err, errlen, "cycle: the saved state does not fit this scene's solver (%s)", lce_strerror(rc));
        return rc;
    }
    /* a half period more from the saved state, to tell the moving components */
    const lce_params *p = lce_split_params(c->s);
    double T0 = TWO_PI / (omega0 > 0.0 ? omega0 : lce_split_omega1(p));
    c->N = steps_of(c, T0, p->dt);
    const double dt = T0 / c->N;
    int n2 = 3 * c->N;
    double *tip = lce_calloc((size_t)n2, sizeof(double));
    if (!tip) return LCE_ENOMEM;
    for (int k = 0; k < n2 && rc == LCE_OK; k++) {
        rc = lce_split_step(c->s, dt, 0);
        if (rc != LCE_OK) break;
        lce_split_accept(c->s, dt);
        tip_of(c->s, &tip[k], NULL, NULL, NULL);
        if (k == n2 - 1 - c->N / 2) rc = cyc_save(c, c->s, c->buf2);
        if (k == n2 - 4) rc = cyc_save(c, c->s, c->buf5);
        if (k == n2 - 3) rc = cyc_save(c, c->s, c->buf3);
        if (k == n2 - 2) rc = cyc_save(c, c->s, c->buf4);
    }
    if (rc != LCE_OK) {
        lce_free(tip);
        return fail_msg(c->s, rc, err, errlen);
    }
    double T = T0, amp = 0.0;
    if (measure(tip, n2, dt, &T, &amp) && fabs(T - T0) < 0.3 * T0) T0 = T;
    lce_free(tip);
    c->T = T0;
    c->amp_start = amp;
    return finish_start(c, c->buf2, err, errlen);
}

int lce_cycle_start_from(lce_cycle *c, const lce_cycle *prev, char *err, size_t errlen)
{
    if (!prev->solved || prev->tot != c->tot || prev->ne != c->ne) {
        lce_errmsg(err, errlen, "cycle: the previous cycle %s", prev->solved ? "has another state layout" : "is not solved");
        return LCE_EARG;
    }
    for (int k = 0; k < c->ne; k++)
        if (prev->len[k] != c->len[k]) {
            lce_errmsg(err, errlen, "cycle: the previous cycle has another state layout");
            return LCE_EARG;
        }
    memcpy(c->buf, prev->tpl, c->tot);
    for (int j = 0; j < prev->n; j++) *(double *)(void *)(c->buf + prev->uoff[j]) = prev->z[j] * prev->scale[j];
    int rc = cyc_restore(c, c->s, c->buf);
    if (rc != LCE_OK) return rc;
    c->N = prev->N;
    c->T = prev->T;
    const double dt = c->T / c->N;
    set_dt(c->s, dt);
    const int n2 = 4 * c->N;   /* an even number of periods: the ringing's sign as the start's */
    for (int k = 0; k < n2 && rc == LCE_OK; k++) {
        rc = lce_split_step(c->s, dt, 0);
        if (rc != LCE_OK) break;
        lce_split_accept(c->s, dt);
        if (k == n2 - 1 - c->N / 2) rc = cyc_save(c, c->s, c->buf2);
        if (k == n2 - 4) rc = cyc_save(c, c->s, c->buf5);
        if (k == n2 - 3) rc = cyc_save(c, c->s, c->buf3);
        if (k == n2 - 2) rc = cyc_save(c, c->s, c->buf4);
    }
    if (rc != LCE_OK) return fail_msg(c->s, rc, err, errlen);
    c->amp_start = prev->tip_amp;
    return finish_start(c, c->buf2, err, errlen);
}

/* ---- the orbit's figures -------------------------------------------------------- */

/* Extremes of the periodic samples y[0..n-1] refined by the parabola through each
 * discrete extreme and its neighbours (cyclically). */
static void extremes(const double *y, int n, double *lo, double *hi)
{
    int imax = 0, imin = 0;
    for (int k = 1; k < n; k++) {
        if (y[k] > y[imax]) imax = k;
        if (y[k] < y[imin]) imin = k;
    }
    const int ix[2] = {imax, imin};
    double out[2];
    for (int q = 0; q < 2; q++) {
        int k = ix[q];
        double ym = y[(k - 1 + n) % n], y0 = y[k], yp = y[(k + 1) % n];
        double den = ym - 2.0 * y0 + yp;
        out[q] = den != 0.0 ? y0 - 0.125 * (yp - ym) * (yp - ym) / den : y0;
    }
    *hi = out[0];
    *lo = out[1];
}

int cyc_figures(lce_cycle *c)
{
    int rc = LCE_OK;
    lce_split *s = c->s;
    const double dt = c->T / c->N;
    memcpy(c->buf, c->tpl, c->tot);
    put(c, c->buf, c->z);
    if ((rc = cyc_restore(c, s, c->buf)) != LCE_OK) return rc;
    set_dt(s, dt);
    double *y = c->kv;   /* scratch: N + 1 <= the Krylov store */
    double xm = 0.0, Wl0, Wd0, Wl1 = 0.0, Wd1 = 0.0, xx;
    tip_of(s, &y[0], &xx, &Wl0, &Wd0);
    c->maps++;
    for (int k = 0; k < c->N; k++) {
        if ((rc = lce_split_step(s, dt, 0)) != LCE_OK) return rc;
        lce_split_accept(s, dt);
        tip_of(s, &y[k], &xx, &Wl1, &Wd1);
        xm += xx;
    }
    double lo, hi;
    extremes(y, c->N, &lo, &hi);
    c->tip_amp = 0.5 * (hi - lo);
    c->tip_mean = 0.5 * (hi + lo);
    c->tip_x_mean = xm / c->N;
    c->W_light = Wl1 - Wl0;
    c->W_diss = Wd1 - Wd0;
    return LCE_OK;
}

int lce_cycle_orbit(lce_cycle *c, void (*row)(void *ctx, const double *v), void *ctx)
{
    lce_split *s = c->s;
    const double dt = c->T / c->N;
    memcpy(c->buf, c->tpl, c->tot);
    put(c, c->buf, c->z);
    int rc = cyc_restore(c, s, c->buf);
    if (rc != LCE_OK) return rc;
    set_dt(s, dt);
    double v[CYC_NHIST];
    const double t0 = lce_split_time(s);
    lce_split_history_values(s, 0.0, v);
    v[0] = 0.0;
    row(ctx, v);
    for (int k = 0; k < c->N; k++) {
        if ((rc = lce_split_step(s, dt, 0)) != LCE_OK) return rc;
        lce_split_accept(s, dt);
        lce_split_history_values(s, dt, v);
        v[0] = lce_split_time(s) - t0;
        row(ctx, v);
    }
    return LCE_OK;
}

void lce_cycle_get(const lce_cycle *c, lce_cycle_result *r)
{
    *r = c->res;
    r->T = c->T;
    r->freq = 1.0 / c->T;
    r->n_steps = c->N;
    r->dt = c->T / c->N;
    r->tip_amp = c->tip_amp;
    r->tip_mean = c->tip_mean;
    r->tip_x_mean = c->tip_x_mean;
    r->maps = c->maps;
    r->unknowns = c->n;
    r->W_light = c->W_light;
    r->W_diss = c->W_diss;
    r->t_warm = c->t_warm;
}

double *lce_cycle_x(lce_cycle *c, int *n, double *T)
{
    *n = c->n;
    *T = c->T;
    for (int j = 0; j < c->n; j++) c->zbest[j] = c->z[j] * c->scale[j];
    return c->zbest;
}

int lce_cycle_map(lce_cycle *c, const double *x, double T, double *Px)
{
    for (int j = 0; j < c->n; j++) c->t1[j] = x[j] / c->scale[j];
    int rc = cyc_map_on(c, c->s, c->t1, T, c->t2, NULL, NULL, 1);
    if (rc != LCE_OK) return rc;
    for (int j = 0; j < c->n; j++) Px[j] = c->t2[j] * c->scale[j];
    return LCE_OK;
}

int lce_cycle_run(lce_cycle *c, const double *x, double T, int periods, double *tip)
{
    for (int j = 0; j < c->n; j++) c->t1[j] = x[j] / c->scale[j];
    return cyc_map_on(c, c->s, c->t1, T, NULL, NULL, tip, periods);
}
