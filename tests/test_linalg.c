/* test_linalg.c -- the solver objects of linalg.h against LAPACK and exact solutions:
 * the written-out banded substitution equals dgbtrs to round-off (with row interchanges,
 * several right-hand sides, ldb > n, every band shape the rod could use), solves A x = b
 * to a residual at round-off, and refuses a singular factor; the SPD tridiagonal object
 * reproduces the exact solution of a discrete Laplacian. */
#include <check.h>
#include <lapacke.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "linalg.h"
#include "util_check.h"

/* deterministic pseudo-random numbers in [-0.5, 0.5) */
static double rnd(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return (double)((*s >> 8) & 0xffffff) / 16777216.0 - 0.5;
}

/* Fill a random band matrix with a weak diagonal (0.1 + noise), so partial pivoting
 * really interchanges rows; keep a copy of the unfactored matrix in A0. */
static void fill(lce_band *b, unsigned seed, lce_band *A0)
{
    lce_band_zero(b);
    for (int j = 0; j < b->n; j++)
        for (int i = j - b->ku; i <= j + b->kl; i++)
            if (i >= 0 && i < b->n) *lce_band_ref(b, i, j) = rnd(&seed) + (i == j ? 0.1 : 0.0);
    memcpy(A0->ab, b->ab, (size_t)b->ldab * (size_t)b->n * sizeof(double));
}

static int swaps(const lce_band *b)
{
    int k = 0;
    for (int j = 0; j < b->n; j++) k += b->ipiv[j] != j + 1;
    return k;
}

START_TEST(test_band_equals_dgbtrs)
{
    const int shapes[][3] = {{83, 5, 5}, {1, 0, 0}, {2, 1, 1}, {7, 0, 3}, {7, 3, 0}, {40, 2, 6}, {12, 11, 11}};
    const int nrhs = 3;
    int total_swaps = 0;
    for (size_t k = 0; k < sizeof shapes / sizeof shapes[0]; k++) {
        const int n = shapes[k][0], kl = shapes[k][1], ku = shapes[k][2], ldb = n + 2;
        lce_band *b = lce_band_alloc(n, kl, ku), *A0 = lce_band_alloc(n, kl, ku);
        ck_assert_ptr_nonnull(b);
        ck_assert_ptr_nonnull(A0);
        fill(b, 7u + (unsigned)k, A0);
        ck_assert_int_eq(lce_band_factor(b), 0);
        total_swaps += swaps(b);
        double *B = malloc(sizeof(double) * (size_t)(ldb * nrhs)), *C = malloc(sizeof(double) * (size_t)(ldb * nrhs));
        double *y = malloc(sizeof(double) * (size_t)n);
        unsigned s = 99u;
        for (int i = 0; i < ldb * nrhs; i++) B[i] = C[i] = rnd(&s);
        ck_assert_int_eq(lce_band_solve(b, B, nrhs, ldb), 0);
        ck_assert_int_eq((int)LAPACKE_dgbtrs_work(LAPACK_COL_MAJOR, 'N', n, kl, ku, nrhs, b->ab, b->ldab,
                                                  b->ipiv, C, ldb), 0);
        for (int r = 0; r < nrhs; r++) {
            double xmax = 0.0, dmax = 0.0;
            for (int i = 0; i < n; i++) {
                xmax = fmax(xmax, fabs(C[r * ldb + i]));
                dmax = fmax(dmax, fabs(B[r * ldb + i] - C[r * ldb + i]));
            }
            /* same operations, possibly another association order: round-off only */
            ck_assert_msg(dmax <= 1e-13 * xmax, "n=%d kl=%d ku=%d rhs %d: |x - x_dgbtrs| = %.3e (|x| %.3e)",
                          n, kl, ku, r, dmax, xmax);
            /* the solution solves the unfactored system: residual at round-off */
            lce_band_matvec(A0, B + r * ldb, y);
            double rmax = 0.0;
            unsigned s2 = 99u;
            for (int q = 0; q < r * ldb; q++) rnd(&s2);
            for (int i = 0; i < n; i++) rmax = fmax(rmax, fabs(y[i] - rnd(&s2)));
            ck_assert_msg(rmax <= 1e-12 * (1.0 + xmax), "n=%d: residual %.3e", n, rmax);
            /* the padding rows below n are not touched */
            for (int i = n; i < ldb; i++) ck_assert_double_eq(B[r * ldb + i], C[r * ldb + i]);
        }
        free(B);
        free(C);
        free(y);
        lce_band_free(b);
        lce_band_free(A0);
    }
    ck_assert_msg(total_swaps > 10, "pivoting not exercised (%d interchanges)", total_swaps);
}
END_TEST

START_TEST(test_band_singular)
{
    /* second column zero: dgbtrf reports info = 2, the solve refuses the zero pivot */
    lce_band *b = lce_band_alloc(4, 1, 1);
    for (int i = 0; i < 4; i++) *lce_band_ref(b, i, i) = 2.0;
    *lce_band_ref(b, 1, 1) = 0.0;
    ck_assert_int_eq(lce_band_factor(b), 2);
    double x[4] = {1, 1, 1, 1};
    ck_assert_int_gt(lce_band_solve(b, x, 1, 4), 0);
    ck_assert_int_lt(lce_band_solve(b, x, 1, 3), 0);   /* ldb < n */
    lce_band_free(b);
}
END_TEST

/* -u'' = 1 on (0, 1), u(0) = u(1) = 0, 3-point stencil: the discrete solution is the
 * exact parabola u = x (1 - x)/2 at the nodes (the stencil is exact for quadratics). */
START_TEST(test_sptri_laplacian)
{
    const int n = 99, nrhs = 2;
    const double hx = 1.0 / (n + 1);
    lce_sptri *t = lce_sptri_alloc(n);
    ck_assert_ptr_nonnull(t);
    for (int i = 0; i < n; i++) t->d[i] = 2.0;
    for (int i = 0; i < n - 1; i++) t->e[i] = -1.0;
    ck_assert_int_eq(lce_sptri_factor(t), 0);
    double B[2 * 99];
    for (int i = 0; i < n; i++) {
        B[i] = hx * hx;            /* f = 1 */
        B[n + i] = 2.0 * hx * hx;  /* f = 2 */
    }
    ck_assert_int_eq(lce_sptri_solve(t, B, nrhs, n), 0);
    double emax = 0.0;
    for (int i = 0; i < n; i++) {
        double x = (i + 1) * hx, u = 0.5 * x * (1.0 - x);
        emax = fmax(emax, fabs(B[i] - u));
        emax = fmax(emax, fabs(B[n + i] - 2.0 * u));
    }
    ck_assert_msg(emax <= 1e-13, "max error %.3e", emax);
    /* not positive definite: dpttrf refuses */
    t->d[5] = -1.0;
    ck_assert_int_gt(lce_sptri_factor(t), 0);
    ck_assert_int_lt(lce_sptri_solve(t, B, 1, n), 0);
    lce_sptri_free(t);
}
END_TEST

/* LCE_ASSERT (lce_assert.h) in LCE_CHECKS builds (make asan): an entry outside the band
 * aborts instead of writing into the neighbouring column; in other builds it is free. */
/* The pencil's shifted LU (lce_dense_zpencil): for A = B diag(d), B an SPD tridiagonal, the
 * generalized eigenvalues are d_k with eigenvectors e_k: (A - s B)^{-1} B e_k = e_k/(d_k - s)
 * exactly, to round-off. */
START_TEST(test_dense_zpencil)
{
    enum { n = 6 };
    double A[n * n] = {0}, B[n * n] = {0}, x[2 * n], dd[n];
    for (int i = 0; i < n; i++) {
        dd[i] = -0.5 * (i + 1);
        B[i + n * i] = 4.0;
        if (i > 0) B[i + n * (i - 1)] = B[(i - 1) + n * i] = 1.0;
    }
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) A[i + n * j] = B[i + n * j] * dd[j];
    lce_dense *d = lce_dense_alloc(n);
    ck_assert_ptr_nonnull(d);
    const double sr = -1.2, si = 0.7;
    ck_assert_int_eq(lce_dense_zpencil(d, n, A, B, sr, si), 0);
    double worst = 0.0;
    for (int k = 0; k < n; k++) {
        for (int i = 0; i < n; i++) {   /* B e_k */
            x[2 * i] = B[i + n * k];
            x[2 * i + 1] = 0.0;
        }
        ck_assert_int_eq(lce_dense_zsolve(d, n, x), 0);
        const double dr = dd[k] - sr, di = -si, q = dr * dr + di * di;   /* 1/(d_k - s) */
        for (int i = 0; i < n; i++) {
            const double er = x[2 * i] - (i == k ? dr / q : 0.0), ei = x[2 * i + 1] - (i == k ? -di / q : 0.0);
            worst = fmax(worst, hypot(er, ei));
        }
    }
    fprintf(stderr, "dense pencil: (A - s B)^{-1} B e_k against e_k/(d_k - s): %.2e\n", worst);
    ck_assert_double_lt(worst, 1e-14);
    ck_assert_int_lt(lce_dense_zpencil(d, n + 1, A, B, sr, si), 0);
    lce_dense_free(d);
}
END_TEST

START_TEST(test_band_ref_outside_band)
{
    lce_band *b = lce_band_alloc(10, 2, 1);
    ck_assert_ptr_nonnull(b);
    *lce_band_ref(b, 5, 3) = 1.0;   /* i - j = kl: inside */
#ifdef LCE_CHECKS
    fprintf(stderr, "LCE_CHECKS build: lce_band_ref(5, 2) outside kl = 2 must abort\n");
    lce_band_ref(b, 5, 2);
    ck_abort_msg("no abort");
#endif
    lce_band_free(b);
}
END_TEST

static Suite *linalg_suite(void)
{
    Suite *s = suite_create("linalg");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_band_equals_dgbtrs);
    tcase_add_test(tc, test_band_singular);
    tcase_add_test(tc, test_sptri_laplacian);
    tcase_add_test(tc, test_dense_zpencil);
#ifdef LCE_CHECKS
    tcase_add_test_raise_signal(tc, test_band_ref_outside_band, SIGABRT);
#else
    tcase_add_test(tc, test_band_ref_outside_band);
#endif
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(linalg_suite());
}
