/* linalg.c -- tridiagonal (SPD) and banded LU solver objects over LAPACKE `_work` calls. */
#include "linalg.h"

#include <lapacke.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"

lce_sptri *lce_sptri_alloc(int n)
{
    if (n < 1) return NULL;
    lce_sptri *t = lce_calloc(1, sizeof *t);
    if (!t) return NULL;
    t->n = n;
    t->d = lce_calloc((size_t)n, sizeof *t->d);
    t->e = lce_calloc((size_t)(n > 1 ? n - 1 : 1), sizeof *t->e);
    if (!t->d || !t->e) { lce_sptri_free(t); return NULL; }
    return t;
}

void lce_sptri_free(lce_sptri *t)
{
    if (!t) return;
    lce_free(t->d);
    lce_free(t->e);
    lce_free(t);
}

int lce_sptri_factor(lce_sptri *t)
{
    lapack_int info = LAPACKE_dpttrf_work(t->n, t->d, t->e);
    t->factored = (info == 0);
    return (int)info;
}

int lce_sptri_solve(lce_sptri *t, double *B, int nrhs, int ldb)
{
    if (!t->factored) return -1;
    LCE_ASSERT(nrhs >= 0 && ldb >= t->n);
    return (int)LAPACKE_dpttrs_work(LAPACK_COL_MAJOR, t->n, nrhs, t->d, t->e, B, ldb);
}

lce_band *lce_band_alloc(int n, int kl, int ku)
{
    if (n < 1 || kl < 0 || ku < 0) return NULL;
    lce_band *b = lce_calloc(1, sizeof *b);
    if (!b) return NULL;
    b->n = n;
    b->kl = kl;
    b->ku = ku;
    b->ldab = 2 * kl + ku + 1;
    b->ab = lce_calloc((size_t)b->ldab * (size_t)n, sizeof *b->ab);
    b->ipiv = lce_calloc((size_t)n, sizeof *b->ipiv);
    b->rdiag = lce_calloc((size_t)n, sizeof *b->rdiag);
    if (!b->ab || !b->ipiv || !b->rdiag) { lce_band_free(b); return NULL; }
    return b;
}

void lce_band_free(lce_band *b)
{
    if (!b) return;
    lce_free(b->ab);
    lce_free(b->ipiv);
    lce_free(b->rdiag);
    lce_free(b);
}

/* Only the band rows kl .. 2 kl + ku of each column: dgbtrf sets the kl rows of fill-in
 * above them itself (and zeroing them cost ~10k instructions a Jacobian of the rod). */
void lce_band_zero(lce_band *b)
{
    const int m = b->kl + b->ku + 1;
    for (int j = 0; j < b->n; j++) memset(b->ab + b->kl + (long)j * b->ldab, 0, (size_t)m * sizeof *b->ab);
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
    int info = (int)LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, b->n, b->n, b->kl, b->ku, b->ab,
                                        b->ldab, b->ipiv);
    /* reciprocals of U's diagonal for the solves (0 marks a zero pivot, info > 0) */
    for (int j = 0; j < b->n; j++) {
        double u = b->ab[(b->kl + b->ku) + (long)j * b->ldab];
        b->rdiag[j] = u != 0.0 ? 1.0 / u : 0.0;
    }
    return info;
}

/* Forward and back substitution with dgbtrf's factors, written out: dgbtrs makes one
 * BLAS call (dswap/dger, then dtbsv's daxpy) per column, which at the rod's size
 * (n ~ 80, kl = ku = 5) costs 2.2-3.0 us a solve against 0.8-1.1 us here (make bench's
 * machine, micro-benchmark quoted in README).  The operations of dgbtrs in its order
 * (L^-1 with the row interchanges of ipiv, then U^-1 with its kl + ku superdiagonals),
 * except that U's diagonal is applied as the reciprocal kept at factor time (the
 * division was the latency of the back substitution): results agree with dgbtrs to
 * round-off (tests/test_linalg.c). */
/* y[i] -= a c[i], i < m, two at a time (SSE2 pairs: the same operations, element by
 * element, as the scalar loop; no contraction to FMA in ISO C mode). */
typedef double v2d __attribute__((vector_size(16)));
static inline __attribute__((always_inline)) void axpy_neg(double *y, double a, const double *c,
                                                           const int m)
{
    const v2d av = {a, a};
    int i = 0;
    for (; i + 1 < m; i += 2) {
        v2d yv, cv;
        memcpy(&yv, y + i, sizeof yv);
        memcpy(&cv, c + i, sizeof cv);
        yv -= av * cv;
        memcpy(y + i, &yv, sizeof yv);
    }
    if (i < m) y[i] -= a * c[i];
}

/* One right-hand side; kl and kd = kl + ku compile-time constants where inlined with
 * them (the rod's kl = ku = 5: the inner loops unrolled), the same operations in the
 * same order either way.  0, or j + 1 for a zero pivot U(j, j). */
static inline __attribute__((always_inline)) int band_solve1(const lce_band *b, double *x,
                                                             const int kl, const int kd)
{
    const int n = b->n, ld = b->ldab;
    for (int j = 0; j < n - 1; j++) {      /* L: unit lower, kl multipliers a column */
        const int l = b->ipiv[j] - 1;
        const double xj = x[l];
        if (l != j) {
            x[l] = x[j];
            x[j] = xj;
        }
        const double *c = b->ab + kd + 1 + (long)j * ld;
        if (j + kl < n) {
            axpy_neg(x + j + 1, xj, c, kl);
        } else {
            for (int i = 0; i < n - 1 - j; i++) x[j + 1 + i] -= xj * c[i];
        }
    }
    for (int j = n - 1; j >= 0; j--) {     /* U: upper, kl + ku superdiagonals */
        const double *c = b->ab + (long)j * ld;
        if (b->rdiag[j] == 0.0) return j + 1;   /* singular U (dgbtrf reported it) */
        const double xj = x[j] * b->rdiag[j];
        x[j] = xj;
        if (j >= kd) {
            axpy_neg(x + j - kd, xj, c, kd);
        } else {
            for (int i = 0; i < j; i++) x[i] -= xj * c[kd + i - j];
        }
    }
    return 0;
}

int lce_band_solve(lce_band *b, double *B, int nrhs, int ldb)
{
    const int n = b->n, kl = b->kl, kd = b->kl + b->ku;
    if (n < 0 || nrhs < 0 || ldb < (n > 1 ? n : 1)) return -1;
    for (int r = 0; r < nrhs; r++) {
        double *x = B + (long)r * ldb;
        const int rc = kl == 5 && kd == 10 ? band_solve1(b, x, 5, 10) : band_solve1(b, x, kl, kd);
        if (rc) return rc;
    }
    return 0;
}
