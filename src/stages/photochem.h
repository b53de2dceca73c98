/* photochem.h -- Beer-Lambert attenuation (eq. 5) and the cis fraction (eq. 2) on
 * n_z equal layers through the thickness of each of n_cs cross-sections; the heat
 * source of eq. (4); the strain moments of eqs. (10)-(11).
 *
 * Layout: a[i*n_z + j], cross-section i, layer j; j = 0 is the bottom layer
 * (z in [-h/2, -h/2+dz]), j = n_z-1 the top; dz = h/n_z; layer centres
 * z_j = -h/2 + (j + 1/2) dz.  Values are layer averages.
 */
#ifndef LCE_PHOTOCHEM_H
#define LCE_PHOTOCHEM_H

#include "lce_state.h"
#include "params.h"

typedef struct {
    int n_cs, n_z;
    double dz;                /* layer thickness [m] */
    double *nc0;              /* n_c at the start of the step [n_cs*n_z] */
    double *nc;               /* n_c at the end of the step (current iterate) */
    double *J;                /* layer-average intensity at the end of the step [W/m^2] */
    double *H;                /* heat source (eq. 4), layer and time average over the step [W/m^3] */
    double *H1;               /* heat source (eq. 4) at the end of the step, layer average [W/m^3] */
    double *scratch;          /* private work space [5*n_z] (decay = on uses 5 columns,
                               * decay = off 2) */
    /* private cache (decay = off): m = expm1((dz/d)(1 - n_c)) per layer, the factor the
     * exact update multiplies; m0 belongs to nc0 when mtag0[k] == nc0[k] (so a caller
     * that writes nc0 directly only costs a recomputation, never a wrong answer). */
    double *m0, *m, *mtag0;
    const lce_params *p;
} lce_photo;

/* All memory is taken here; n_c = 0 everywhere (docs/keys.md).  NULL on failure, with the
 * reason in *rc if rc is not NULL: LCE_EARG (bad sizes or parameters) or LCE_ENOMEM. */
lce_photo *lce_photo_alloc(const lce_params *p, int n_cs, int *rc);
void lce_photo_free(lce_photo *ph);

/* Advance eq. (2) over [t, t+dt] from nc0 to nc, with the light entering cross-section i
 * through face0[i] with Jsurf0[i] at the start of the step and through face1[i] with
 * Jsurf1[i] at its end (both for the light phase of this step; see light.h).
 * decay = off: exact in z and, for constant Jsurf, in t (int Jsurf dt by the trapezoid:
 * second order when theta moves); decay = on: second order (trapezoid of J, one
 * predictor-corrector).  A flip of the lit face within the step splits the fluence into
 * the two triangles of the linear signed intensity.  H is exact for the computed n_c
 * (zeta (n_c' - n_c)/(Gamma dt) with decay off).  J is the end-of-step layer average,
 * H1 the source at the end of the step.  Fills nc, J, H, H1.  May be called many times for one step
 * (staggered iteration): it always restarts from nc0.  Returns LCE_OK, LCE_ENAN (non-finite
 * input or result) or LCE_EARG (dt <= 0).  Allocates nothing. */
int lce_photo_step(lce_photo *ph, double dt, const double *Jsurf0, const signed char *face0,
                   const double *Jsurf1, const signed char *face1);

/* Accept the step: nc0 <- nc. */
void lce_photo_accept(lce_photo *ph);
/* The kinetics' actual rate over the pending step: max over every layer of |nc - nc0| / dt
 * [1/s] (call before lce_photo_accept). */
double lce_photo_max_rate(const lce_photo *ph, double dt);

/* The arrays carried from step to step (lce_state.h): n_c and the exact update's cache,
 * the last step's J, H, H1.  Pointers into ph; list them again after each step. */
void lce_photo_state(lce_photo *ph, lce_state *st);

/* Strain moments per cross-section from layer values of n_c and T (T may be NULL when
 * effects = chemical; the thermal term is dropped for chemical, the chemical term for
 * thermal): eps_p = -C_ch n_c - C_th (T - T_0) (eq. 1),
 *   eps_bar[i] = <eps_p>            (spontaneous extension, eq. 10)
 *   kappa_s[i] = (A/I) <-z eps_p>   (spontaneous curvature [1/m], eq. 11)
 * <eps_p> is the layer mean (exact for layer averages); the first moment is integrated by
 * parts from the exact interface values of int eps dz with Gregory's rule (photochem.c):
 * exact for polynomial profiles up to degree 4, ~6th order for smooth ones (the midpoint
 * rule alone: 1/n_z^2). */
void lce_photo_strain(const lce_params *p, int n_cs, int n_z, const double *nc,
                      const double *T, double *eps_bar, double *kappa_s);

/* The n_z error model of the spontaneous curvature (photochem.c; measured by
 * tests/nz_error.sh): the expected largest relative error over a run for n_z layers of
 * optical thickness (h/d)/n_z, and the smallest n_z >= 4 whose error stays below `target`
 * with a factor 2 to spare.  Warnings (lce_warn.h) where n_z is coarser than that for the
 * target 1e-4 (effects = thermal: none here; heat.c has the thermal part). */
double lce_photo_nz_error(const lce_params *p, int n_z);
int lce_photo_nz_needed(const lce_params *p, double target);
void lce_photo_warnings(const lce_params *p, lce_warnings *w);

/* The semi-discrete cis kinetics of one column, the right-hand side that lce_photo_step
 * integrates (eqs. 2, 4, 5 on the layers; the stability analysis linearizes it): light
 * entering through `face` (+1 top, -1 bottom) with Jin >= 0 [W/m^2], layer values
 * nc[n_z] (the column layout above), c = dz/d, a_j = c (1 - n_j), E_j = e^{-a_j},
 * J_in,j the intensity entering layer j (Beer-Lambert from the lit face), Ja_j =
 * J_in,j (1 - E_j) what the layer absorbs:
 *   rate_j = Gamma Jl_j (1 - n_j) - decay n_j/tau = (Gamma/c) Ja_j - decay n_j/tau [1/s]
 *   H_j    = zeta <n_t J>_j + decay (U - Delta) n_j/tau = (zeta/c) Ja_j + ...  [W/m^3]
 * (Jl = Ja/a the layer-average intensity; decay = 1 when the key is on).  Derivatives,
 * column-major n_z x n_z ([j + n_z k] = d out_j/d n_k: lower triangular in the order
 * from the lit face), and by Jin [n_z].  Any output may be NULL.  Allocates nothing. */
void lce_photo_column(const lce_params *p, int n_z, int face, double Jin, const double *nc,
                      double *rate, double *H, double *drate_dn, double *drate_dJ,
                      double *dH_dn, double *dH_dJ);

/* The steady profile of a column under constant light (decay = on): the fixed point of
 * lce_photo_step.  Marching from the lit face, layer j's n solves
 *   (Gamma tau/c) J_in,j (1 - e^{-c (1 - n)}) = n,
 * one monotone scalar equation (left side decreasing in n, right side increasing),
 * solved by Newton from n = 1, which descends monotonically for this concave function,
 * until the iterates stop moving (round-off); then J_in,j+1 = J_in,j e^{-a_j}.
 * Writes nc[n_z].  LCE_OK, or LCE_EARG (Jin < 0 or not finite, or decay = off with
 * Jin > 0 and Gamma > 0: n_c then grows until full bleaching, no steady state). */
int lce_photo_column_steady(const lce_params *p, int n_z, int face, double Jin, double *nc);

#endif
