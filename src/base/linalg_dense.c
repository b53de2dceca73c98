/* linalg_dense.c -- dense solver object (linalg.h) over LAPACKE `_work` calls: the
 * workspace of every operation is queried and taken at alloc. */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "lce_alloc.h"
#include "linalg.h"

/* The largest optimal workspace of the operations on n x n matrices. */
static int query_lwork(int n)
{
    double q[4] = {0};
    double one = 0.0;
    int ld = n;
    (void)LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'N', 'V', n, &one, ld, &one, &one, &one, 1,
                             &one, ld, &q[0], -1);
    (void)LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, n, n, &one, ld, &one, &q[1], -1);
    (void)LAPACKE_dorgqr_work(LAPACK_COL_MAJOR, n, n, n, &one, ld, &one, &q[2], -1);
    (void)LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'L', n, &one, ld, &one, ld, &one, &q[3], -1);
    double m = 4.0 * n;
    for (int k = 0; k < 4; k++) m = fmax(m, q[k]);
    return (int)m + 1;
}

lce_dense *lce_dense_alloc(int n)
{
    if (n < 1) return NULL;
    lce_dense *d = lce_calloc(1, sizeof *d);
    if (!d) return NULL;
    const size_t nn = (size_t)n * (size_t)n;
    d->n = n;
    d->lwork = query_lwork(n);
    d->wr = lce_calloc((size_t)n, sizeof(double));
    d->wi = lce_calloc((size_t)n, sizeof(double));
    d->vr = lce_calloc(nn, sizeof(double));
    d->tau = lce_calloc((size_t)n, sizeof(double));
    d->work = lce_calloc((size_t)d->lwork, sizeof(double));
    d->ipiv = lce_calloc((size_t)n, sizeof(int));
    d->z = lce_calloc(nn, sizeof(double complex));
    if (!d->wr || !d->wi || !d->vr || !d->tau || !d->work || !d->ipiv || !d->z) {
        lce_dense_free(d);
        return NULL;
    }
    return d;
}

void lce_dense_free(lce_dense *d)
{
    if (!d) return;
    lce_free(d->wr);
    lce_free(d->wi);
    lce_free(d->vr);
    lce_free(d->tau);
    lce_free(d->work);
    lce_free(d->ipiv);
    lce_free(d->z);
    lce_free(d);
}

int lce_dense_eig(lce_dense *d, int n, double *A, int vectors)
{
    if (n < 1 || n > d->n) return -1;
    double dummy = 0.0;
    return (int)LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'N', vectors ? 'V' : 'N', n, A, n, d->wr,
                                   d->wi, &dummy, 1, vectors ? d->vr : &dummy, vectors ? n : 1,
                                   d->work, d->lwork);
}

int lce_dense_lu_solve(lce_dense *d, int n, double *A, double *B, int nrhs)
{
    if (n < 1 || n > d->n) return -1;
    return (int)LAPACKE_dgesv_work(LAPACK_COL_MAJOR, n, nrhs, A, n, d->ipiv, B, n);
}

int lce_dense_chol(int n, double *A)
{
    return (int)LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'L', n, A, n);
}

int lce_dense_chol_solve(int n, const double *A, double *B, int nrhs)
{
    return (int)LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'L', n, nrhs, A, n, B, n);
}

int lce_dense_nullspace(lce_dense *d, int m, int n, const double *G, double *Z, double *rcond)
{
    if (m < 0 || m >= n || n > d->n) return -1;
    /* Q R = G^T (n x m) in vr, then the full n x n Q; Z = its last n - m columns */
    double *Q = d->vr;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < n; j++) Q[j + (size_t)n * i] = G[i + (size_t)m * j];
    int info = m ? (int)LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, n, m, Q, n, d->tau, d->work, d->lwork) : 0;
    if (info) return info;
    double rmin = INFINITY, rmax = 0.0;
    for (int i = 0; i < m; i++) {
        const double r = fabs(Q[i + (size_t)n * i]);
        rmin = fmin(rmin, r);
        rmax = fmax(rmax, r);
    }
    *rcond = m ? (rmax > 0.0 ? rmin / rmax : 0.0) : 1.0;
    if (m) info = (int)LAPACKE_dorgqr_work(LAPACK_COL_MAJOR, n, n, m, Q, n, d->tau, d->work, d->lwork);
    else {
        memset(Q, 0, (size_t)n * (size_t)n * sizeof *Q);
        for (int i = 0; i < n; i++) Q[i + (size_t)n * i] = 1.0;
    }
    if (info) return info;
    memcpy(Z, Q + (size_t)n * m, (size_t)n * (size_t)(n - m) * sizeof *Z);
    return 0;
}

int lce_dense_sygv(lce_dense *d, int n, double *K, double *M, double *w)
{
    if (n < 1 || n > d->n) return -1;
    return (int)LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'L', n, K, n, M, n, w, d->work, d->lwork);
}

int lce_dense_zshift(lce_dense *d, int n, const double *A, double sr, double si)
{
    if (n < 1 || n > d->n) return -1;
    double complex *Z = d->z, s = sr + si * I;
    for (size_t k = 0; k < (size_t)n * (size_t)n; k++) Z[k] = A[k];
    for (int i = 0; i < n; i++) Z[i + (size_t)n * i] -= s;
    return (int)LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, n, n, Z, n, d->ipiv);
}

int lce_dense_zpencil(lce_dense *d, int n, const double *A, const double *B, double sr, double si)
{
    if (n < 1 || n > d->n) return -1;
    double complex *Z = d->z, s = sr + si * I;
    for (size_t k = 0; k < (size_t)n * (size_t)n; k++) Z[k] = A[k] - s * B[k];
    return (int)LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, n, n, Z, n, d->ipiv);
}

int lce_dense_zsolve(lce_dense *d, int n, double *x)
{
    if (n < 1 || n > d->n) return -1;
    return (int)LAPACKE_zgetrs_work(LAPACK_COL_MAJOR, 'N', n, 1, d->z, n, d->ipiv,
                                    (double complex *)(void *)x, n);
}
