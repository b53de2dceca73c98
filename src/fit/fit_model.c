/* fit_model.c -- the model of a fit: the scene run in memory at the data's times, for a
 * set of parameter points at once, on `jobs` threads (one solver each: the library keeps
 * no mutable global state on this path but the allocator's counters, which are atomic),
 * and which keys a fit may take (fit.h). */
#include "fit_impl.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

#include "lce_alloc.h"
#include "split.h"

/* ---- the keys ------------------------------------------------------------------------ */

/* Why the scene's model leaves key `k` without effect, or NULL (params.c warns of the
 * same settings for the keys it can see unused). */
static const char *inert(const lce_params *p, const char *k)
{
    static const char *const HEAT[] = {"zeta", "C_th", "c_s", "k_a", "h_c", "T_env", "T_0", "U_minus_Delta", NULL};
    if (p->effects == LCE_FX_CHEMICAL)
        for (int i = 0; HEAT[i]; i++)
            if (!strcmp(k, HEAT[i])) return "the scene's model has no heat (effects = chemical)";
    if (p->effects == LCE_FX_CHEMICAL && !p->inertia && !strcmp(k, "rho"))
        return "rho acts only in the heat equation and the inertia (effects = chemical, inertia = off)";
    if (p->effects == LCE_FX_THERMAL && !strcmp(k, "C_ch")) return "the scene's model has no chemical strain (effects = thermal)";
    if (!p->decay && (!strcmp(k, "tau") || !strcmp(k, "U_minus_Delta"))) return "acts only with decay = on";
    if (!p->inertia && (!strcmp(k, "damping") || !strcmp(k, "eta") || !strcmp(k, "rho_inf")))
        return "acts only with inertia = on";
    if (p->bc == LCE_BC_CLAMPED_CLAMPED &&
        (!strcmp(k, "tip_mass") || !strcmp(k, "tip_force_x") || !strcmp(k, "tip_force_y") || !strcmp(k, "tip_angle0")))
        return "acts only with bc = clamped-free";
    if (!p->inertia && p->gravity == 0 && !strcmp(k, "tip_mass")) return "acts only with inertia = on or gravity != 0";
    if (p->pulse_off == 0 && !strcmp(k, "pulse_on")) return "acts only with pulse_off > 0 (steady light)";
    return NULL;
}

int lce_fit_keys(const lce_params *p, const char *list, int *key, int *nkey, char *err, size_t errlen)
{
    *nkey = 0;
    const char *a = list;
    char q[64];
    if (!list || !*list) {
        lce_errmsg(err, errlen, "--fit: no key given (e.g. --fit zeta,C_th)");
        return LCE_EPARSE;
    }
    for (;;) {
        const char *e = strchr(a, ',');
        size_t n = e ? (size_t)(e - a) : strlen(a);
        lce_params_quote(q, sizeof q, a, n);
        int k = -1;
        for (int i = 0; i < lce_params_nkeys(); i++)
            if (strlen(lce_params_key(i)) == n && !strncmp(lce_params_key(i), a, n)) k = i;
        lce_key_info in;
        const char *why = NULL;
        if (k < 0) {
            const char *sug = lce_params_suggest(a, n);
            lce_errmsg(err, errlen, "--fit: key '%s': no such key%s%s%s", q, sug ? " (did you mean '" : "",
                       sug ? sug : "", sug ? "'?)" : "");
            return LCE_EPARSE;
        }
        lce_params_key_info(k, &in);
        if (in.kind != LCE_KEY_REAL) why = "not a number key (a word or a count cannot be fitted)";
        else if (strcmp(in.group, "Geometry and material") && strcmp(in.group, "Light") && strcmp(in.group, "Model"))
            why = "a run or discretization setting, not a property of the beam or the light";
        else why = inert(p, in.name);
        for (int j = 0; j < *nkey && !why; j++)
            if (key[j] == k) why = "given twice";
        if (!why && *nkey >= LCE_FIT_MAXKEY) why = "more keys than a fit takes (8)";
        if (why) {
            lce_errmsg(err, errlen, "--fit: key '%s': %s", q, why);
            return LCE_EPARSE;
        }
        key[(*nkey)++] = k;
        if (!e) break;
        a = e + 1;
    }
    return LCE_OK;
}

/* ---- one run ------------------------------------------------------------------------- */

int fit_set(lce_params *q, const int *key, int nkey, const double *v, char *err, size_t errlen)
{
    for (int k = 0; k < nkey; k++) {
        char kv[128];
        snprintf(kv, sizeof kv, "%s=%.17g", lce_params_key(key[k]), v[k]);
        int rc = lce_params_set(q, kv, err, errlen);
        if (rc != LCE_OK) return rc;
    }
    return lce_params_validate(q, err, errlen);
}

static void on_row(void *ctx, int i, const double *row)
{
    double *rows = ctx;
    memcpy(rows + (size_t)i * (size_t)lce_split_history_ncol(), row, (size_t)lce_split_history_ncol() * sizeof *row);
}

/* The rows of the data's times at the key values v, into rows [nrow * NH]. */
static int run_one(const fit_model *m, const double *v, double *rows)
{
    lce_params q = *m->base;
    char err[512];
    int rc = fit_set(&q, m->key, m->nkey, v, err, sizeof err);
    if (rc != LCE_OK) return rc;
    lce_split *s = lce_split_alloc(&q, &rc);
    if (!s) return rc;
    rc = lce_split_run_at(s, m->d->t, m->d->nrow, on_row, rows, m->stop);
    lce_split_free(s);
    return rc;
}

typedef struct {
    const fit_model *m;
    int npt;
    const double *v;
    double *rows;
    int *rc;
    atomic_int next;
} pool;

static void *worker(void *arg)
{
    pool *P = arg;
    const size_t per = (size_t)P->m->d->nrow * (size_t)lce_split_history_ncol();
    for (int i; (i = atomic_fetch_add(&P->next, 1)) < P->npt;)
        P->rc[i] = run_one(P->m, P->v + (size_t)i * P->m->nkey, P->rows + (size_t)i * per);
    return NULL;
}

int fit_eval(const fit_model *m, int npt, const double *v, double *rows, int *rc, int jobs)
{
    pool P = {m, npt, v, rows, rc, 0};
    pthread_t th[LCE_FIT_MAXTHREADS];
    int nt = 0;
    if (jobs > npt) jobs = npt;
    if (jobs > LCE_FIT_MAXTHREADS) jobs = LCE_FIT_MAXTHREADS;
    for (int j = 1; j < jobs; j++)
        if (pthread_create(&th[nt], NULL, worker, &P) == 0) nt++;
    worker(&P);   /* this thread takes its share too (all of it if no thread started) */
    for (int j = 0; j < nt; j++) pthread_join(th[j], NULL);
    int bad = LCE_OK;
    for (int i = 0; i < npt; i++)
        if (rc[i] != LCE_OK && bad == LCE_OK) bad = rc[i];
    return bad;
}
