/* fit_impl.h -- private to src/fit/ (tests may include it). */
#ifndef LCE_FIT_IMPL_H
#define LCE_FIT_IMPL_H

#include "fit.h"

#define LCE_FIT_MAXTHREADS 64

/* What a model run needs: the scene with its discretization frozen, the data's times,
 * the keys set by value. */
typedef struct {
    const lce_params *base;
    const lce_fit_data *d;
    const int *key;
    int nkey;
    volatile sig_atomic_t *stop;
} fit_model;

/* Set key[k] = v[k] on q (as --set does: the table's ranges checked) and validate. */
int fit_set(lce_params *q, const int *key, int nkey, const double *v, char *err, size_t errlen);
/* Run the scene at npt points (v: npt x nkey key values) into rows (npt blocks of
 * nrow x lce_split_history_ncol()), rc[i] each run's code, on up to `jobs` threads.
 * Returns the first failure's code or LCE_OK. */
int fit_eval(const fit_model *m, int npt, const double *v, double *rows, int *rc, int jobs);

/* Symmetric eigen-decomposition of the K x K matrix a (destroyed) by cyclic Jacobi:
 * eigenvalues descending into ev, eigenvector i into row i of vt. */
void fit_eig(int K, double *a, double *ev, double *vt);

/* The identifiability of the answer (fit_ident.c): directions of r->vt whose singular
 * value is below r->sv_floor marked undetermined, their keys' errors set to INFINITY,
 * and a warning per direction: the keys, the combination that is determined and the
 * history columns (d_all: the derivative of every history column at every data time by
 * x, [nrow x NH x K]; noise: each column's model error over the step) that would
 * separate them. */
void fit_identify(lce_fit_result *r, const lce_fit_data *d, const double *d_all, const double *noise,
                  const double *scale);

#endif
