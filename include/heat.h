/* heat.h -- eq. (3) through the thickness of every cross-section, Robin faces (12)-(13),
 * no conduction along S.  Same layer layout as photochem.h (T[i*n_z + j]).
 *
 * Two methods behind one interface (selected once from params->heat_model):
 *   CN     conservative finite volumes in z, Crank-Nicolson in time, with L-stable
 *          backward-Euler substeps after a discontinuity of the source;
 *   LUMPED uniform T in z (valid when the thickness diffusion time << dt and Biot << 1).
 */
#ifndef LCE_HEAT_H
#define LCE_HEAT_H

#include "linalg.h"
#include "params.h"

typedef struct {
    int n_cs, n_z;
    int lumped;                /* 1: lumped model in force */
    double dz;
    double *T0;                /* T at the start of the step [K] [n_cs*n_z] */
    double *T;                 /* T at the end of the step */
    double *rhs;               /* private: right-hand sides [n_cs*n_z] */
    lce_sptri *A;              /* private: the CN/BE matrix, factored once per dt */
    double dt_factored;        /* the dt the factors belong to (0: none) */
    const lce_params *p;
    long n_factor;             /* counters */
} lce_heat;

/* T = T_0 everywhere.  NULL on failure. */
lce_heat *lce_heat_alloc(const lce_params *p, int n_cs);
void lce_heat_free(lce_heat *ht);

/* Advance from T0 to T over dt with the heat source H (layer and time average over the
 * step, [W/m^3], n_cs*n_z).  `restart` = 1 when the source jumped at the start of this
 * step (light switch, first step): the step is then damped (no CN ringing).  May be
 * called many times for one step; it always restarts from T0.  LCE_OK, LCE_ENAN or
 * LCE_ELAPACK. */
int lce_heat_step(lce_heat *ht, double dt, const double *H, int restart);

/* Accept the step: T0 <- T. */
void lce_heat_accept(lce_heat *ht);

#endif
