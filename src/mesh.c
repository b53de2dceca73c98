/* mesh.c -- element boundaries along S: geometric grading toward the clamp, nodes on the
 * edges of the lit interval. */
#include "mesh.h"

#include <math.h>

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
    return LCE_OK;
}
