/* util_stab.c -- see util_stab.h. */
#include "util_stab.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rod_impl.h"

void stab_seed(lce_split *s, const lce_stab *st, const double *x, double eps)
{
    const int nz = st->n_z, ncs = st->n_cs, N = st->N;
    ck_assert_int_eq(s->n_cs, ncs);
    ck_assert_int_eq(s->n_z, nz);
    for (int i = 0; i < s->n_all; i++) {
        const int src = i < ncs ? i : ncs - 1;   /* the probe: a copy of the last section */
        for (int j = 0; j < nz; j++) {
            const size_t k = (size_t)i * nz + j, ks = (size_t)src * nz + j;
            const double dn = x && i < ncs ? eps * x[st->in + ks] : 0.0;
            s->ph->nc0[k] = s->ph->nc[k] = st->nc[ks] + dn;
            if (s->ht) {
                const double dT = x && i < ncs ? eps * x[st->iT + ks] : 0.0;
                s->ht->T_n[k] = s->ht->T[k] = st->T[ks] + dT;
            }
        }
    }
    lce_rod *r = s->rod;
    rod_priv *P = r->priv;
    memcpy(P->u_acc, st->u, (size_t)N * sizeof(double));
    memset(P->v_acc, 0, 3 * (size_t)(P->n + 1) * sizeof(double));
    for (int a = 0; x && a < st->nqf; a++) {
        const int slot = st->qidx[a];
        P->u_acc[slot] += eps * x[st->iq + a];
        P->v_acc[3 * (slot / 5) + slot % 5] = eps * x[st->iv + a] * P->t_scale;   /* d/dtau */
    }
    memcpy(P->u, P->u_acc, (size_t)N * sizeof(double));
    for (int e = 0; e < P->n; e++)
        for (int q = 0; q < r->nq; q++)
            P->thq_acc[r->nq * e + q] = rod_theta_linear(r, P->u_acc, e, r->xi[q]);
    P->need_init = 1;
    lce_rod_reject(r);   /* publish the accepted state */
    memcpy(s->theta0, r->theta_q, (size_t)ncs * sizeof(double));
    s->theta0[ncs] = lce_rod_theta_at(r, s->probe_e, s->probe_xi);
    for (int e = 0; e < P->n; e++) {
        s->lam_it[e] = r->stretch[e];
        s->kap_it[e] = r->kappa[e];
    }
    s->have_prev = 0;
}

int stab_run(lce_split *s, double t_end, double *t, double *y, int nmax)
{
    const double dt = s->p->dt;
    int k = 0, restart = 1;
    t[k] = s->t;
    y[k++] = s->rod->y[s->n_s];
    while (s->t < t_end - 1e-12 && k < nmax) {
        ck_assert_int_eq(lce_split_step(s, dt, restart), LCE_OK);
        lce_split_accept(s, dt);
        restart = 0;
        t[k] = s->t;
        y[k++] = s->rod->y[s->n_s];
    }
    return k;
}

const lce_stab_mode *stab_near(const lce_stab *st, double omega)
{
    const lce_stab_mode *best = NULL;
    for (int k = 0; k < st->n_modes; k++)
        if (st->modes[k].im > 0.0 && (!best || fabs(st->modes[k].im - omega) < fabs(best->im - omega)))
            best = &st->modes[k];
    return best;
}

double stab_rotary_share(const lce_stab *st, int k)
{
    const int nqf = st->nqf, my = st->my, N = st->N;
    double *q = calloc((size_t)nqf, sizeof *q), rot = 0.0, tot = 0.0;
    ck_assert_ptr_nonnull(q);
    for (int a = 0; a < nqf; a++)
        for (int b = 0; b < my; b++) q[a] += st->Z[a + (size_t)nqf * b] * st->phi[b + (size_t)my * k];
    for (int a = 0; a < nqf; a++) {
        const int sa = st->qidx[a];
        for (int b = 0; b < nqf; b++) tot += q[a] * st->M[sa + (size_t)N * st->qidx[b]] * q[b];
        if (sa % 5 == 2) rot += st->M[sa + (size_t)N * sa] * q[a] * q[a];
    }
    free(q);
    return rot / tot;
}
