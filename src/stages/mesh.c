/* mesh.c -- element boundaries along S: geometric grading toward the clamp, nodes on the
 * edges of the lit interval. */
#include "mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "lce_alloc.h"

int lce_mesh_build(const lce_params *p, double *S)
{
    int n = p->n_s;
    if (n < 1 || !(p->L > 0) || !(p->mesh_grade >= 1)) return LCE_EARG;
    /* sizes h_k = h_0 q^k, q^(n-1) = mesh_grade, sum = L */
    double q = n > 1 ? pow(p->mesh_grade, 1.0 / (n - 1)) : 1.0;
    double sum = 0.0, hk = 1.0;
    S[0] = 0.0;
    for (int k = 0; k < n; k++) { sum += hk; S[k + 1] = sum; hk *= q; }
    for (int k = 1; k < n; k++) S[k] *= p->L / sum;
    S[n] = p->L;
    /* snap the nearest interior node onto each lit edge, keeping the order strict */
    double edges[2] = {p->lit_from * p->L, p->lit_to * p->L};
    int fixed[2] = {-1, -1};
    for (int e = 0; e < 2; e++) {
        double s = edges[e];
        if (!(s > 0.0 && s < p->L)) continue;
        int best = -1;
        double dbest = INFINITY;
        for (int k = 1; k < n; k++) {
            if (k == fixed[0]) continue;
            double dk = fabs(S[k] - s);
            if (dk < dbest) { dbest = dk; best = k; }
        }
        if (best < 0) continue;
        if (s <= S[best - 1] || s >= S[best + 1]) continue; /* would cross a neighbour */
        if (fixed[0] >= 0 && ((best < fixed[0] && s >= S[fixed[0]]) || (best > fixed[0] && s <= S[fixed[0]])))
            continue;
        S[best] = s;
        fixed[e] = best;
    }
    for (int k = 0; k < n; k++)
        if (!(S[k + 1] > S[k])) return LCE_EARG;
    /* the contract: no element is partly lit */
    for (int e = 0; e < 2; e++)
        if (edges[e] > 0.0 && edges[e] < p->L && fixed[e] < 0) return LCE_EARG;
    return LCE_OK;
}

int lce_mesh_validate(const lce_params *p, char *err, size_t errlen)
{
    double *S = lce_calloc((size_t)p->n_s + 1, sizeof *S);
    if (!S) {
        snprintf(err, errlen, "%s: out of memory for the mesh", p->file);
        return LCE_ENOMEM;
    }
    int rc = lce_mesh_build(p, S);
    lce_free(S);
    if (rc == LCE_OK) return LCE_OK;
    char why[200];
    snprintf(why, sizeof why,
             "%d elements (mesh_grade %g) cannot put nodes on both lit edges %g L and %g L; "
             "use more elements", p->n_s, p->mesh_grade, p->lit_from, p->lit_to);
    return lce_params_key_error(p, "n_s", err, errlen, why);
}
