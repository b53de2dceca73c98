/* fit.h -- calibration: scene keys fitted to measured histories (docs/fit.md).
 *
 * Above split (it runs the scene in memory with lce_split_run_at, the model evaluated at
 * the data's own times), beside main; never prints.
 *
 * The data: a table like history.tsv, "# t COL ..." (any of history.tsv's columns, SI
 * units), rows at increasing times in [0, t_end], "nan" for a missing value, optional
 * columns "sigma_COL" with each value's standard deviation (lce_fit_data_read).
 *
 * The fit (lce_fit_run): weighted least squares, chi2 = sum ((model - data) / sigma)^2,
 * by bounded Levenberg-Marquardt in scaled parameters x (x = ln v for a key whose range
 * keeps it positive, else x = v / |start|), inside the key table's ranges.  Jacobian by
 * finite differences, the steps chosen against the run's own error (tol): forward
 * differences h = sqrt(eps) while iterating, central h = eps^(1/3) at the answer for the
 * uncertainties; the runs of one Jacobian go to `jobs` threads, one solver each.  Stops
 * when the Gauss-Newton step would lower chi2 by less than LCE_FIT_DCHI2 (the answer is
 * then within ~0.1 standard error of the minimum), or the run budget is spent.  Without
 * sigma_COL the noise of each column is estimated from its residuals (reduced chi2 = 1
 * by construction).  Covariance (J^T J)^-1 in x at the answer; standard errors and 95 %
 * intervals (Student's t with the dof when the noise is estimated, else the normal
 * 1.96), back in the key's units (log keys: delta method for the error, exp of the
 * interval in x).  Identifiability: the singular values of the weighted Jacobian in x;
 * a direction whose singular value is within the Jacobian's own error bound (the run's
 * error over the step) is not determined by the data: its keys get no error (inf), a
 * warning names them, the combination that is determined and the model columns that
 * would separate them.
 */
#ifndef LCE_FIT_H
#define LCE_FIT_H

#include <signal.h>
#include <stddef.h>

#include "lce_warn.h"
#include "params.h"

#define LCE_FIT_MAXKEY 8      /* keys fitted at once */
#define LCE_FIT_MAXCOL 24     /* data columns (sigma_ columns not counted) */
#define LCE_FIT_DCHI2 1e-2    /* stop: the Gauss-Newton step would lower chi2 by less */

typedef struct {
    char path[256];
    int nrow, ncol;
    int col[LCE_FIT_MAXCOL];  /* history column (lce_split_history_col) of data column c */
    int has_sig[LCE_FIT_MAXCOL];
    double *t;                /* [nrow] */
    double *y;                /* [nrow * ncol], row-major; NaN missing */
    double *sig;              /* [nrow * ncol]; NaN where the column has no sigma */
    int nobs;                 /* finite values of y */
} lce_fit_data;

/* Read and check the data file against the scene p (its t_end, its model: a column the
 * model does not compute, T_max with effects = chemical, is refused).  On failure
 * LCE_EPARSE (or LCE_EIO, LCE_ENOMEM) and one line "FILE:LINE: column 'x': reason" (or
 * "FILE:LINE: reason") in err; d is then empty.  _parse: the same from memory. */
int lce_fit_data_read(lce_fit_data *d, const char *path, const lce_params *p, char *err, size_t errlen);
int lce_fit_data_parse(lce_fit_data *d, const char *name, const char *buf, size_t len, const lce_params *p,
                       char *err, size_t errlen);
void lce_fit_data_free(lce_fit_data *d);

/* The keys of "KEY[,KEY...]": each a real key of the table, of the physics (not run or
 * discretization), that the scene's model lets act (not C_th with effects = chemical,
 * ...), at most LCE_FIT_MAXKEY, none twice.  key[] gets lce_params_key indices.  LCE_OK,
 * or LCE_EPARSE with "--fit: key 'x': reason" in err. */
int lce_fit_keys(const lce_params *p, const char *list, int *key, int *nkey, char *err, size_t errlen);

typedef struct {
    int jobs;                 /* threads for the runs of a Jacobian (< 1: 1) */
    int max_runs;             /* run budget (< 1: LCE_FIT_RUNS_DEFAULT) */
    volatile sig_atomic_t *stop;   /* polled by every run; may be NULL */
} lce_fit_opts;
#define LCE_FIT_RUNS_DEFAULT 120

enum { LCE_FIT_CONVERGED = 0, LCE_FIT_DEGENERATE, LCE_FIT_AT_BOUND, LCE_FIT_BUDGET, LCE_FIT_STALLED };
const char *lce_fit_status_word(int status);

typedef struct {
    int nkey;
    int key[LCE_FIT_MAXKEY];
    int logs[LCE_FIT_MAXKEY];     /* 1: x = ln v */
    double start[LCE_FIT_MAXKEY], value[LCE_FIT_MAXKEY];
    double se[LCE_FIT_MAXKEY];    /* standard error [key's unit]; INFINITY: not determined */
    double lo95[LCE_FIT_MAXKEY], hi95[LCE_FIT_MAXKEY];
    int at_bound[LCE_FIT_MAXKEY];
    double corr[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY];   /* of x; NaN where not determined */
    double cov[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY];    /* of x */
    double sv[LCE_FIT_MAXKEY];    /* singular values of the weighted Jacobian in x, descending */
    double vt[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY];     /* row i: the direction of sv[i] in x */
    double sv_floor;              /* the Jacobian's own error bound: sv below it undetermined */
    int undetermined[LCE_FIT_MAXKEY];               /* direction i */
    double chi2;
    int nobs, dof, runs, iters, status;
    int sigma_estimated;          /* some column's noise came from its residuals */
    double sigma_col[LCE_FIT_MAXCOL];   /* that estimate [column's unit]; NaN: given */
    double tq;                    /* the quantile of the 95 % intervals */
    double h_iter, h_final;       /* finite-difference steps in x */
    double *model;                /* [nrow * ncol] at the answer */
    lce_params best;              /* the scene with the fitted values (frozen discretization) */
    lce_warnings warn;            /* identifiability, noise, bounds, the discretization */
} lce_fit_result;

/* Fit keys key[0..nkey) of the validated scene p to the data d.  LCE_OK (r filled; its
 * status says how it ended, r->warn what the user must know); LCE_ENOMEM; LCE_EINTR
 * (stopped); a solver failure code when the run at the start fails (message in err). */
int lce_fit_run(const lce_params *p, const lce_fit_data *d, const int *key, int nkey, const lce_fit_opts *o,
                lce_fit_result *r, char *err, size_t errlen);
void lce_fit_result_free(lce_fit_result *r);

/* Two-sided 95 % quantile of Student's t with dof degrees of freedom (dof <= 0: the
 * normal's 1.959964). */
double lce_fit_t95(int dof);

#endif
