/* linalg.h -- tridiagonal and banded solver objects over LAPACKE.
 *
 * Knows no physics.  Each object owns its storage in LAPACK layout (column-major),
 * factors once when the caller says the matrix changed, and solves many right-hand
 * sides.  Only the LAPACKE `_work` entry points are used: no NaN scans, no transposes,
 * no allocation after _alloc.
 */
#ifndef LCE_LINALG_H
#define LCE_LINALG_H

#include "lce_assert.h"

/* Symmetric positive definite tridiagonal matrix: LDL^T by dpttrf, solves by dpttrs.
 * Fill d[0..n-1] (diagonal) and e[0..n-2] (off-diagonal), then factor. */
typedef struct {
    int n;
    double *d, *e;       /* matrix as filled by the caller; overwritten by the factors */
    int factored;        /* 1 after a successful factor, 0 after the caller refills */
} lce_sptri;

lce_sptri *lce_sptri_alloc(int n);
void lce_sptri_free(lce_sptri *t);
/* Returns 0, or the LAPACK info (> 0: not positive definite, < 0: bad argument). */
int lce_sptri_factor(lce_sptri *t);
/* Solve in place for nrhs columns of B (column-major, leading dimension ldb >= n). */
int lce_sptri_solve(lce_sptri *t, double *B, int nrhs, int ldb);

/* General banded matrix with kl sub- and ku super-diagonals: LU with partial pivoting
 * (dgbtrf), solves by written-out substitution with its factors (see linalg.c).
 * Storage ab is (2*kl+ku+1) x n column-major as dgbtrf wants it; use lce_band_add() /
 * lce_band_ref() with ordinary (i, j) indices. */
typedef struct {
    int n, kl, ku, ldab;
    double *ab;
    int *ipiv;
    double *rdiag;       /* 1/U(j,j) after lce_band_factor (0 for a zero pivot) */
} lce_band;

lce_band *lce_band_alloc(int n, int kl, int ku);
void lce_band_free(lce_band *b);
void lce_band_zero(lce_band *b);
/* Entry (i, j), 0-based; i - j must lie in [-ku, kl] (LCE_ASSERT: checked in LCE_CHECKS
 * builds, make asan). */
static inline double *lce_band_ref(lce_band *b, int i, int j)
{
    LCE_ASSERT(i >= 0 && i < b->n && j >= 0 && j < b->n && i - j <= b->kl && j - i <= b->ku);
    return &b->ab[(b->kl + b->ku + i - j) + (long)j * b->ldab];
}
static inline void lce_band_add(lce_band *b, int i, int j, double v) { *lce_band_ref(b, i, j) += v; }
/* y = A x for the matrix as stored before factoring (tests, residual checks). */
void lce_band_matvec(const lce_band *b, const double *x, double *y);
int lce_band_factor(lce_band *b);
int lce_band_solve(lce_band *b, double *B, int nrhs, int ldb);

/* Dense matrices (column-major, leading dimension = rows) for the stability analysis:
 * one object per problem size n holds the workspace of every operation on matrices of
 * up to n x n (queried from LAPACK at alloc), so nothing allocates afterwards.
 *   lce_dense_eig        eigenvalues (wr + i wi) of the general matrix A (destroyed;
 *                        dgeev with balancing), and the right eigenvectors into vr if
 *                        vectors = 1 (LAPACK's real storage of complex pairs)
 *   lce_dense_lu_solve   A X = B by LU with partial pivoting (dgesv; A overwritten)
 *   lce_dense_chol       A = L L^T of an SPD A (dpotrf, lower), _chol_solve with it
 *   lce_dense_nullspace  an orthonormal basis Z (n x (n - m)) of the null space of the
 *                        m x n matrix G (full row rank m <= n), from the QR of G^T
 *                        (dgeqrf, dorgqr); returns the smallest |R_ii| / max |R_ii| in
 *                        *rcond (a rank check)
 *   lce_dense_sygv       K x = w M x, K symmetric, M SPD (dsygv): w ascending, K
 *                        overwritten by M-orthonormal eigenvectors, M by its factor
 *   lce_dense_zshift     complex LU of A - s I (zgetrf), _zsolve solves with it (for
 *                        inverse iteration about a complex shift s)
 *   lce_dense_zpencil    the same for the pencil: complex LU of A - s B (zgetrf)
 * Return 0, or LAPACK's info (> 0: singular, not converged, not positive definite;
 * < 0: bad argument, or a size beyond the object). */
typedef struct {
    int n;
    double *wr, *wi, *vr;    /* eigenvalues, right eigenvectors (n x n) */
    double *work;            /* LAPACK workspace */
    int lwork;
    int *ipiv;
    double *tau;
    void *z;                 /* complex n x n: the factors of A - s I (or A - s B) */
} lce_dense;

lce_dense *lce_dense_alloc(int n);
void lce_dense_free(lce_dense *d);
int lce_dense_eig(lce_dense *d, int n, double *A, int vectors);
int lce_dense_lu_solve(lce_dense *d, int n, double *A, double *B, int nrhs);
int lce_dense_chol(int n, double *A);
int lce_dense_chol_solve(int n, const double *A, double *B, int nrhs);
int lce_dense_nullspace(lce_dense *d, int m, int n, const double *G, double *Z, double *rcond);
int lce_dense_sygv(lce_dense *d, int n, double *K, double *M, double *w);
int lce_dense_zshift(lce_dense *d, int n, const double *A, double sr, double si);
int lce_dense_zpencil(lce_dense *d, int n, const double *A, const double *B, double sr, double si);
/* x: n complex values as (re, im) pairs, overwritten by (A - s I)^{-1} x (or (A - s B)^{-1} x
 * after lce_dense_zpencil). */
int lce_dense_zsolve(lce_dense *d, int n, double *x);

#endif
