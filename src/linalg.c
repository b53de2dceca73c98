/* linalg.c -- tridiagonal (SPD) and banded LU solver objects over LAPACKE `_work` calls. */
#include "linalg.h"

#include <lapacke.h>
#include <stdlib.h>
#include <string.h>

lce_sptri *lce_sptri_alloc(int n)
{
    if (n < 1) return NULL;
    lce_sptri *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->n = n;
    t->d = calloc((size_t)n, sizeof *t->d);
    t->e = calloc((size_t)(n > 1 ? n - 1 : 1), sizeof *t->e);
    if (!t->d || !t->e) { lce_sptri_free(t); return NULL; }
    return t;
}

void lce_sptri_free(lce_sptri *t)
{
    if (!t) return;
    free(t->d);
    free(t->e);
    free(t);
}

int lce_sptri_factor(lce_sptri *t)
{
    lapack_int info = LAPACKE_dpttrf_work(t->n, t->d, t->e);
    t->factored = (info == 0);
    t->n_factor++;
    return (int)info;
}

int lce_sptri_solve(lce_sptri *t, double *B, int nrhs, int ldb)
{
    if (!t->factored) return -1;
    t->n_solve++;
    return (int)LAPACKE_dpttrs_work(LAPACK_COL_MAJOR, t->n, nrhs, t->d, t->e, B, ldb);
}

lce_band *lce_band_alloc(int n, int kl, int ku)
{
    if (n < 1 || kl < 0 || ku < 0) return NULL;
    lce_band *b = calloc(1, sizeof *b);
    if (!b) return NULL;
    b->n = n;
    b->kl = kl;
    b->ku = ku;
    b->ldab = 2 * kl + ku + 1;
    b->ab = calloc((size_t)b->ldab * (size_t)n, sizeof *b->ab);
    b->ipiv = calloc((size_t)n, sizeof *b->ipiv);
    if (!b->ab || !b->ipiv) { lce_band_free(b); return NULL; }
    return b;
}

void lce_band_free(lce_band *b)
{
    if (!b) return;
    free(b->ab);
    free(b->ipiv);
    free(b);
}

void lce_band_zero(lce_band *b)
{
    memset(b->ab, 0, (size_t)b->ldab * (size_t)b->n * sizeof *b->ab);
}

void lce_band_matvec(const lce_band *b, const double *x, double *y)
{
    for (int i = 0; i < b->n; i++) {
        int j0 = i - b->kl < 0 ? 0 : i - b->kl;
        int j1 = i + b->ku > b->n - 1 ? b->n - 1 : i + b->ku;
        double s = 0.0;
        for (int j = j0; j <= j1; j++)
            s += b->ab[(b->kl + b->ku + i - j) + (long)j * b->ldab] * x[j];
        y[i] = s;
    }
}

int lce_band_factor(lce_band *b)
{
    b->n_factor++;
    return (int)LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, b->n, b->n, b->kl, b->ku, b->ab,
                                    b->ldab, b->ipiv);
}

int lce_band_solve(lce_band *b, double *B, int nrhs, int ldb)
{
    b->n_solve++;
    return (int)LAPACKE_dgbtrs_work(LAPACK_COL_MAJOR, 'N', b->n, b->kl, b->ku, nrhs, b->ab,
                                    b->ldab, b->ipiv, B, ldb);
}
