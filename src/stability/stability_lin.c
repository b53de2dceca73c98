/* stability_lin.c -- the coupled semi-discrete system about the steady state: its full
 * residual and Jacobian (stability.h: unknowns q, f, v, n_c, T), and the exact
 * reduction to an ODE x' = S x, x = (y, y', n_c, T) (stability.h header).
 *
 * Full system, physical time [s], rod variables scaled as the rod's (rod.h):
 *   q' = v
 *   0  = R_f(q, f; eps_bar)                          element rows, algebraic (eqs. 6, 10)
 *   M v' = -c M_t v - R_q(q, f; eps_bar, kappa_s)/t_s^2        node rows (eqs. 8, 9)
 *   n_c' = rate(n_c, J_in(theta_cs(q)))                (eqs. 2, 5, 14-15)
 *   rho c_s T' = -K (T - T_env) + bw .* H(n_c, J_in)   (eqs. 3, 4, 12-13)
 *   eps_bar, kappa_s = lce_photo_strain(n_c, T)        (eqs. 1, 10, 11)
 * A = dF/dx from the stages' linearizations: the rod's static Jacobian K and input
 * derivatives D (rod.h), the column kinetics (photochem.h), the heat operator (heat.h),
 * the strain weights (linear), dJ_in/dtheta = -lit Jbar sgn(c) sin(theta + alpha) and the
 * sections' linear interpolation of the nodal angles.
 *
 * Reduction (exact for the finite spectrum).  Per element, f = p c_hat + Q n_hat (c_hat
 * the unit chord, n_hat across it): the element's c_hat row involves p through the
 * compliance, -dS |c|^2/EA != 0, and is solved for p (Schur complement, which adds
 * the axial stiffness to the node rows); its n_hat row is n_hat . (r_b - r_a) = 0, the
 * unshearability constraint G q = 0, whose multiplier Q enters the node rows as G^T
 * (K is symmetric).  With Z an orthonormal basis of null(G) and q = Z y, v = Z y', the
 * node rows times Z^T lose Q: M_r y'' = -K_r y - C_r y' + F s / t_s^2 with M_r = Z^T M Z.
 * Numerically zero terms the derivation relies on are checked (relative 1e-9). */
#include "stability_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "light.h"
#include "photochem.h"

#define IX(A, ld, i, j) (A)[(size_t)(i) + (size_t)(ld) * (size_t)(j)]

/* u (rod unknowns) from the steady u with the free node slots from q and the forces f. */
static void rod_unknowns(const lce_stab *st, const double *x, double *u)
{
    memcpy(u, st->u, (size_t)st->N * sizeof *u);
    for (int a = 0; a < st->nqf; a++) u[st->qidx[a]] = x[st->iq + a];
    for (int e = 0; e < st->n_s; e++) {
        u[5 * e + 3] = x[st->ifr + 2 * e];
        u[5 * e + 4] = x[st->ifr + 2 * e + 1];
    }
}

void lce_stab_full_state(const lce_stab *st, double *x)
{
    const size_t ncz = (size_t)st->n_cs * st->n_z;
    memset(x, 0, (size_t)st->nf * sizeof *x);
    for (int a = 0; a < st->nqf; a++) x[st->iq + a] = st->u[st->qidx[a]];
    for (int e = 0; e < st->n_s; e++) {
        x[st->ifr + 2 * e] = st->u[5 * e + 3];
        x[st->ifr + 2 * e + 1] = st->u[5 * e + 4];
    }
    memcpy(x + st->in, st->nc, ncz * sizeof *x);
    if (st->use_heat) memcpy(x + st->iT, st->T, ncz * sizeof *x);
}

/* theta at the sections from the nodal angles of u (the linear element: rod_theta_linear) */
static void section_angles(const lce_stab *st, const double *u, double *th)
{
    for (int i = 0; i < st->n_cs; i++) {
        const int e = i / st->nq;
        const double x = st->xi[i % st->nq];
        th[i] = (1.0 - x) * u[5 * e + 2] + x * u[5 * e + 7];
    }
}

int lce_stab_full_residual(lce_stab *st, const double *x, double *F)
{
    const lce_params *p = st->p;
    const int N = st->N, ncs = st->n_cs, nz = st->n_z;
    const size_t ncz = (size_t)ncs * nz;
    double *u = st->work2, *R = u + N, *th = R + N, *Js = th + ncs, *eb = Js + ncs, *ks = eb + ncs;
    signed char *face = st->face;   /* overwritten; stab_fields restores the steady ones */
    const double *nc = x + st->in, *T = st->use_heat ? x + st->iT : NULL;
    rod_unknowns(st, x, u);
    lce_photo_strain(p, ncs, nz, nc, T, eb, ks);
    section_angles(st, u, th);
    lce_light_surface(p, p->J, ncs, st->lit, th, Js, face);
    int rc = lce_rod_eval(st->rod, 0.0, eb, ks, u, R, NULL);
    if (rc != LCE_OK) return rc;
    const double is2 = 1.0 / (st->t_s * st->t_s);
    for (int a = 0; a < st->nqf; a++) {
        const int sa = st->qidx[a];
        F[st->iq + a] = x[st->iv + a];
        double cv = 0.0;
        for (int b = 0; b < st->nqf; b++) cv += IX(st->C, N, sa, st->qidx[b]) * x[st->iv + b];
        F[st->iv + a] = -R[sa] * is2 - cv / st->t_s;
    }
    for (int e = 0; e < st->n_s; e++)   /* + the Kelvin-Voigt strain rate, C_f t_s v */
        for (int d = 0; d < 2; d++) {
            const int r = 5 * e + 3 + d;
            double cv = 0.0;
            for (int b = 0; b < st->nqf; b++) cv += IX(st->C, N, r, st->qidx[b]) * x[st->iv + b];
            F[st->ifr + 2 * e + d] = R[r] + cv * st->t_s;
        }
    for (int i = 0; i < ncs; i++) {
        double *H = st->work2 + 2 * (size_t)N + 6 * (size_t)ncs;
        lce_photo_column(p, nz, face[i], Js[i], nc + (size_t)i * nz, F + st->in + (size_t)i * nz, H,
                         NULL, NULL, NULL, NULL);
        if (!st->use_heat) continue;
        const double *Ti = T + (size_t)i * nz;
        double *FT = F + st->iT + (size_t)i * nz;
        for (int j = 0; j < nz; j++) {
            double k = st->hd[j] * (Ti[j] - p->T_env);
            if (j > 0) k += st->he[j - 1] * (Ti[j - 1] - p->T_env);
            if (j < nz - 1) k += st->he[j] * (Ti[j + 1] - p->T_env);
            FT[j] = -k + st->hbw[j] * H[j];
        }
    }
    for (int k = 0; k < st->nf; k++)
        if (!isfinite(F[k])) return LCE_ENAN;
    (void)ncz;
    return LCE_OK;
}

/* Column of x that node slot `slot` of u occupies (-1: clamped). */
static int qcol(const lce_stab *st, int slot)
{
    for (int a = 0; a < st->nqf; a++)
        if (st->qidx[a] == slot) return st->iq + a;
    return -1;
}

/* The rows of the rod (q, f, v blocks). */
static void rod_rows(lce_stab *st, double *A, double *B)
{
    const int N = st->N, nf = st->nf, ncs = st->n_cs, nz = st->n_z;
    const double is2 = 1.0 / (st->t_s * st->t_s);
    /* rows: node slot -> (row of its v equation, scale); element slot -> (f row, 1) */
    for (int r = 0; r < N; r++) {
        int row;
        double sc;
        const int a = qcol(st, r);
        if (r % 5 >= 3) { row = st->ifr + 2 * (r / 5) + (r % 5 - 3); sc = 1.0; }
        else if (a >= 0) { row = st->iv + (a - st->iq); sc = -is2; }
        else continue;   /* clamped */
        for (int c = 0; c < N; c++) {
            const double k = IX(st->K, N, r, c);
            if (k == 0.0) continue;
            int col = c % 5 >= 3 ? st->ifr + 2 * (c / 5) + (c % 5 - 3) : qcol(st, c);
            if (col >= 0) IX(A, nf, row, col) += sc * k;
        }
        for (int i = 0; i < ncs; i++) {   /* through the strain moments */
            const double de = IX(st->D, N, r, i), dk = IX(st->D, N, r, ncs + i);
            if (de == 0.0 && dk == 0.0) continue;
            for (int j = 0; j < nz; j++) {
                IX(A, nf, row, st->in + i * nz + j) += sc * (de * st->sne[j] + dk * st->snk[j]);
                if (st->use_heat)
                    IX(A, nf, row, st->iT + i * nz + j) += sc * (de * st->ste[j] + dk * st->stk[j]);
            }
        }
        /* damping: node rows M v' = -C v/t_s - ..., element rows 0 = R_f + C_f t_s v (the
         * Kelvin-Voigt strain rate; C is per scaled time) */
        for (int b = 0; b < st->nqf; b++) {
            const double cv = IX(st->C, N, r, st->qidx[b]);
            IX(A, nf, row, st->iv + b) += a >= 0 ? -cv / st->t_s : cv * st->t_s;
            if (a >= 0) IX(B, nf, row, st->iv + b) = IX(st->M, N, r, st->qidx[b]);
        }
    }
    for (int a = 0; a < st->nqf; a++) {   /* q' = v */
        IX(A, nf, st->iq + a, st->iv + a) = 1.0;
        IX(B, nf, st->iq + a, st->iq + a) = 1.0;
    }
}

/* The rows of the photochemistry and heat (n_c, T blocks) with their angle coupling. */
static void field_rows(lce_stab *st, double *A, double *B)
{
    const lce_params *p = st->p;
    const int nf = st->nf, nz = st->n_z, nq = st->nq;
    for (int i = 0; i < st->n_cs; i++) {
        const double *n = st->nc + (size_t)i * nz;
        double *Pn = st->Pn + (size_t)i * nz * nz, *Hn = st->Hn + (size_t)i * nz * nz;
        double *PJ = st->PJ + (size_t)i * nz, *HJ = st->HJ + (size_t)i * nz;
        const double c = cos(st->th[i] + p->alpha), s = sin(st->th[i] + p->alpha);
        if (st->odd[i]) {
            /* at grazing, dark: the face that theta + dtheta lights, with J |s| dtheta
             * signed (its odd part is the true response's: lce_stab_linearize) */
            lce_photo_column(p, nz, s > 0.0 ? -1 : 1, st->Js[i], n, NULL, NULL, Pn, PJ, Hn, HJ);
            st->dJ[i] = st->lit[i] * p->J * fabs(s);
        } else {
            lce_photo_column(p, nz, st->face[i], st->Js[i], n, NULL, NULL, Pn, PJ, Hn, HJ);
            st->dJ[i] = -st->lit[i] * p->J * (c >= 0.0 ? 1.0 : -1.0) * s;
        }
        const int e = i / nq;
        const double x = st->xi[i % nq];
        const int ca = qcol(st, 5 * e + 2), cb = qcol(st, 5 * e + 7);
        for (int j = 0; j < nz; j++) {
            const int rn = st->in + i * nz + j, rT = st->iT + i * nz + j;
            IX(B, nf, rn, rn) = 1.0;
            for (int k = 0; k < nz; k++) IX(A, nf, rn, st->in + i * nz + k) = Pn[j + (size_t)nz * k];
            const double g = PJ[j] * st->dJ[i];
            if (ca >= 0) IX(A, nf, rn, ca) += g * (1.0 - x);
            if (cb >= 0) IX(A, nf, rn, cb) += g * x;
            if (!st->use_heat) continue;
            IX(B, nf, rT, rT) = p->rho * p->c_s;
            IX(A, nf, rT, rT) = -st->hd[j];
            if (j > 0) IX(A, nf, rT, rT - 1) = -st->he[j - 1];
            if (j < nz - 1) IX(A, nf, rT, rT + 1) = -st->he[j];
            for (int k = 0; k < nz; k++)
                IX(A, nf, rT, st->in + i * nz + k) = st->hbw[j] * Hn[j + (size_t)nz * k];
            const double h = st->hbw[j] * HJ[j] * st->dJ[i];
            if (ca >= 0) IX(A, nf, rT, ca) += h * (1.0 - x);
            if (cb >= 0) IX(A, nf, rT, cb) += h * x;
        }
    }
}

int stab_assemble_full(lce_stab *st)
{
    const size_t nf2 = (size_t)st->nf * st->nf;
    int rc = lce_rod_linearize(st->rod, st->eb, st->ks, st->u, st->K, st->M, st->C, st->D, st->cdir);
    if (rc != LCE_OK) return rc;
    memset(st->Afull, 0, nf2 * sizeof(double));
    memset(st->Bfull, 0, nf2 * sizeof(double));
    rod_rows(st, st->Afull, st->Bfull);
    field_rows(st, st->Afull, st->Bfull);
    return LCE_OK;
}

int lce_stab_full_jacobian(lce_stab *st, double *A, double *B)
{
    if (!st->have_steady) return LCE_EARG;
    int rc = stab_fields(st, st->th);   /* the steady fields (a residual call moved face) */
    if (rc == LCE_OK) rc = stab_assemble_full(st);
    if (rc != LCE_OK) return rc;
    const size_t nf2 = (size_t)st->nf * st->nf;
    memcpy(A, st->Afull, nf2 * sizeof *A);
    memcpy(B, st->Bfull, nf2 * sizeof *B);
    return LCE_OK;
}

/* ---- the reduction ------------------------------------------------------------------ */

/* f -> (p, Q) per element: A's f columns times Rot, its f rows times Rot^T. */
static void rotate_forces(lce_stab *st, double *A)
{
    const int nf = st->nf;
    for (int e = 0; e < st->n_s; e++) {
        const double cx = st->cdir[2 * e], cy = st->cdir[2 * e + 1];
        const int k0 = st->ifr + 2 * e, k1 = k0 + 1;
        for (int r = 0; r < nf; r++) {
            const double a = IX(A, nf, r, k0), b = IX(A, nf, r, k1);
            IX(A, nf, r, k0) = a * cx + b * cy;
            IX(A, nf, r, k1) = -a * cy + b * cx;
        }
        for (int c = 0; c < nf; c++) {
            const double a = IX(A, nf, k0, c), b = IX(A, nf, k1, c);
            IX(A, nf, k0, c) = cx * a + cy * b;
            IX(A, nf, k1, c) = -cy * a + cx * b;
        }
    }
}

/* Largest |entry| of rows [r0, r1) in columns [c0, c1) relative to scale. */
static double block_max(const double *A, int ld, int r0, int r1, int c0, int c1)
{
    double v = 0.0;
    for (int c = c0; c < c1; c++)
        for (int r = r0; r < r1; r++) v = fmax(v, fabs(IX(A, ld, r, c)));
    return v;
}

/* Eliminate each element's axial force p (Schur complement); check what must vanish. */
static int eliminate_axial(lce_stab *st, double *A, char *err, size_t errlen)
{
    const int nf = st->nf;
    for (int e = 0; e < st->n_s; e++) {
        const int pe = st->ifr + 2 * e;
        const double piv = IX(A, nf, pe, pe), sc = block_max(A, nf, pe, pe + 1, 0, nf);
        if (!(fabs(piv) > 0.0)) {
            snprintf(err, errlen, "stability: element %d: zero axial compliance pivot", e);
            return LCE_ELAPACK;
        }
        /* the element's p row touches no other force (velocities: Kelvin-Voigt; the
         * fields: through eps_bar) */
        double off = fmax(block_max(A, nf, pe, pe + 1, st->ifr, pe), block_max(A, nf, pe, pe + 1, pe + 1, st->iv));
        if (off > 1e-9 * sc) {
            snprintf(err, errlen, "stability: element %d: axial row couples to %.3g (scale %.3g)", e, off, sc);
            return LCE_ELAPACK;
        }
        for (int r = 0; r < nf; r++) {
            if (r == pe) continue;
            const double f = IX(A, nf, r, pe) / piv;
            if (f == 0.0) continue;
            for (int c = 0; c < nf; c++) IX(A, nf, r, c) -= f * IX(A, nf, pe, c);
            IX(A, nf, r, pe) = 0.0;
        }
    }
    return LCE_OK;
}

/* Z^T X Z (X nqf x nqf in A at rows r0, cols c0) into out (my x my), times s. */
static void project2(const lce_stab *st, const double *A, int r0, int c0, double s, double *out)
{
    const int nf = st->nf, nqf = st->nqf, my = st->my;
    double *XZ = st->work;   /* nqf x my */
    for (int b = 0; b < my; b++)
        for (int a = 0; a < nqf; a++) {
            double v = 0.0;
            for (int k = 0; k < nqf; k++) v += IX(A, nf, r0 + a, c0 + k) * IX(st->Z, nqf, k, b);
            IX(XZ, nqf, a, b) = v;
        }
    for (int b = 0; b < my; b++)
        for (int a = 0; a < my; a++) {
            double v = 0.0;
            for (int k = 0; k < nqf; k++) v += IX(st->Z, nqf, k, a) * IX(XZ, nqf, k, b);
            IX(out, my, a, b) = s * v;
        }
}

/* The rod's own modes at the equilibrium: K_r phi = omega^2 M_r phi. */
static int rod_modes(lce_stab *st)
{
    const int my = st->my;
    double *K = st->phi, *M = st->work;
    for (int b = 0; b < my; b++)
        for (int a = 0; a < my; a++) {
            IX(K, my, a, b) = 0.5 * (IX(st->Kr, my, a, b) + IX(st->Kr, my, b, a));
            IX(M, my, a, b) = 0.5 * (IX(st->Mr, my, a, b) + IX(st->Mr, my, b, a));
        }
    if (lce_dense_sygv(st->dn, my, K, M, st->omega) != 0) return LCE_ELAPACK;
    for (int k = 0; k < my; k++) st->omega[k] = st->omega[k] > 0.0 ? sqrt(st->omega[k]) : -sqrt(-st->omega[k]);
    return LCE_OK;
}

/* Z, an orthonormal basis of null(G) (G n_s x nqf), by the QR of G^T in node frames: each
 * free node's displacement split along the chord of the element before it (t) and across
 * it (n), the (n, theta) dofs of every node first and the t dofs last.  The Householder
 * reflectors pivot on the rows the constraints act on, so the t dofs, which carry the
 * axial stiffness EA/dS (~(12/h^2) dS^2 of the bending's: 4e8 L^-2 EI on 128 elements),
 * stay out of the bending directions (exactly on the straight beam).  In the dofs' own
 * order the pivots fall on x dofs too and Z mixes them in: the slow eigenvalues then
 * carry EA/EI round-off (3e-7 relative at n_s = 96-128). */
static int constraint_nullspace(lce_stab *st, const double *G)
{
    const int n = st->n_s, nqf = st->nqf, nfree = nqf / 3, my = st->my;
    double *Gt = st->work;   /* G in the node frames, n x nqf */
    for (int k = 0; k < nfree; k++) {
        const int i = st->qidx[3 * k] / 5;   /* node; its chord: element i - 1 */
        const double cx = st->cdir[2 * (i - 1)], cy = st->cdir[2 * (i - 1) + 1];
        for (int e = 0; e < n; e++) {
            const double gx = IX(G, n, e, 3 * k), gy = IX(G, n, e, 3 * k + 1);
            IX(Gt, n, e, 2 * k) = -cy * gx + cx * gy;            /* n */
            IX(Gt, n, e, 2 * k + 1) = IX(G, n, e, 3 * k + 2);    /* theta */
            IX(Gt, n, e, 2 * nfree + k) = cx * gx + cy * gy;     /* t */
        }
    }
    int rc = lce_dense_nullspace(st->dn, n, nqf, Gt, st->work2, &st->info.rcond_G);
    if (rc != 0) return rc;
    const double *Zt = st->work2;
    for (int b = 0; b < my; b++)
        for (int k = 0; k < nfree; k++) {
            const int i = st->qidx[3 * k] / 5;
            const double cx = st->cdir[2 * (i - 1)], cy = st->cdir[2 * (i - 1) + 1];
            const double zn = IX(Zt, nqf, 2 * k, b), zt = IX(Zt, nqf, 2 * nfree + k, b);
            IX(st->Z, nqf, 3 * k, b) = cx * zt - cy * zn;
            IX(st->Z, nqf, 3 * k + 1, b) = cy * zt + cx * zn;
            IX(st->Z, nqf, 3 * k + 2, b) = IX(Zt, nqf, 2 * k + 1, b);
        }
    return 0;
}

/* The reduced system as the pencil B x' = A x with B = diag(I, M_r, I): A = S but for the
 * w rows, which stay M_r y'' = -K_r y - C_r y' + F s (already in Ap), rows and columns
 * equilibrated (largest |entry| of A, B 1 per row, then per column; x = pcs .* x_p).
 * S = B^{-1} A spans the rotary and axial modes (|S| ~ omega_max^2 ~ 1e14 1/s^2 on 100
 * elements) through M_r^{-1} (the rotary inertia is (h/L)^2/12 of the translational):
 * the slow eigenvalues of the explicit S carry a round-off of eps |S| / omega_1 (2e-4
 * relative at n_s = 96 with Kelvin-Voigt damping), those of the pencil, by inverse
 * iteration on A - s B, the accuracy of K_r, C_r, M_r themselves (docs/stability.md). */
static void build_pencil(lce_stab *st)
{
    const int m = st->m, my = st->my;
    double *A = st->Ap, *B = st->Bp, *cs = st->pcs, *rs = st->work;
    for (int c = 0; c < m; c++)
        for (int a = 0; a < m; a++)
            if (a < my || a >= 2 * my) IX(A, m, a, c) = IX(st->Sred, m, a, c);
    memset(B, 0, (size_t)m * m * sizeof *B);
    for (int a = 0; a < m; a++) IX(B, m, a, a) = 1.0;
    for (int b = 0; b < my; b++)
        for (int a = 0; a < my; a++) IX(B, m, my + a, my + b) = IX(st->Mr, my, a, b);
    for (int a = 0; a < m; a++) rs[a] = 0.0;
    for (int c = 0; c < m; c++)
        for (int a = 0; a < m; a++) rs[a] = fmax(rs[a], fmax(fabs(IX(A, m, a, c)), fabs(IX(B, m, a, c))));
    for (int a = 0; a < m; a++) rs[a] = rs[a] > 0.0 ? 1.0 / rs[a] : 1.0;
    for (int c = 0; c < m; c++) {
        double v = 0.0;
        for (int a = 0; a < m; a++) v = fmax(v, rs[a] * fmax(fabs(IX(A, m, a, c)), fabs(IX(B, m, a, c))));
        cs[c] = v > 0.0 ? 1.0 / v : 1.0;
        for (int a = 0; a < m; a++) {
            IX(A, m, a, c) *= rs[a] * cs[c];
            IX(B, m, a, c) *= rs[a] * cs[c];
        }
    }
}

int stab_reduce(lce_stab *st, char *err, size_t errlen)
{
    const int nf = st->nf, nqf = st->nqf, my = st->my, n = st->n_s, m = st->m;
    const int ncz = st->n_cs * st->n_z, nfld = st->nf - st->in;   /* n_c (+ T) unknowns */
    double *A = st->Afull;
    rotate_forces(st, A);
    int rc = eliminate_axial(st, A, err, errlen);
    if (rc != LCE_OK) return rc;
    /* G: the transverse rows; they must touch positions only */
    double *G = st->work2;   /* n x nqf */
    double gsc = 0.0, goff = 0.0;
    for (int e = 0; e < n; e++) {
        const int qe = st->ifr + 2 * e + 1;
        for (int a = 0; a < nqf; a++) {
            IX(G, n, e, a) = IX(A, nf, qe, st->iq + a);
            gsc = fmax(gsc, fabs(IX(G, n, e, a)));
        }
        goff = fmax(goff, block_max(A, nf, qe, qe + 1, st->ifr, nf));
    }
    /* ... and their multipliers reach the node rows as G^T: Z^T A_vQ = 0 below */
    if (goff > 1e-9 * gsc) {
        snprintf(err, errlen, "stability: the transverse element rows are not holonomic (%.3g)", goff / gsc);
        return LCE_ELAPACK;
    }
    if (constraint_nullspace(st, G) != 0 || st->info.rcond_G < 1e-12) {
        snprintf(err, errlen, "stability: the constraint Jacobian is rank deficient (%.3g)", st->info.rcond_G);
        return LCE_ELAPACK;
    }
    double qsc = 0.0, qoff = 0.0;
    for (int e = 0; e < n; e++) {
        const int qe = st->ifr + 2 * e + 1;
        for (int b = 0; b < my; b++) {
            double v = 0.0;
            for (int k = 0; k < nqf; k++) {
                v += IX(st->Z, nqf, k, b) * IX(A, nf, st->iv + k, qe);
                qsc = fmax(qsc, fabs(IX(A, nf, st->iv + k, qe)));
            }
            qoff = fmax(qoff, fabs(v));
        }
    }
    if (qoff > 1e-9 * qsc) {
        snprintf(err, errlen, "stability: the transverse forces do not drop out of the node rows (%.3g)",
                 qoff / qsc);
        return LCE_ELAPACK;
    }
    /* M_r, K_r = -Z^T A_vq Z, C_r = -Z^T A_vv Z */
    double *Cr = st->work2;   /* my x my */
    project2(st, st->Bfull, st->iv, st->iv, 1.0, st->Mr);
    project2(st, A, st->iv, st->iq, -1.0, st->Kr);
    project2(st, A, st->iv, st->iv, -1.0, Cr);
    double *S = st->Sred;
    memset(S, 0, (size_t)m * m * sizeof *S);
    const int iw = my, ifl = 2 * my;   /* reduced offsets: y, w, fields */
    for (int a = 0; a < my; a++) IX(S, m, a, iw + a) = 1.0;
    /* w rows (before M_r^{-1}): -K_r, -C_r, Z^T A_v,fields */
    for (int b = 0; b < my; b++)
        for (int a = 0; a < my; a++) {
            IX(S, m, iw + a, b) = -IX(st->Kr, my, a, b);
            IX(S, m, iw + a, iw + b) = -IX(Cr, my, a, b);
        }
    for (int c = 0; c < nfld; c++)
        for (int a = 0; a < my; a++) {
            double v = 0.0;
            for (int k = 0; k < nqf; k++) v += IX(st->Z, nqf, k, a) * IX(A, nf, st->iv + k, st->in + c);
            IX(S, m, iw + a, ifl + c) = v;
        }
    /* M_r^{-1} on the w rows */
    double *L = st->work;
    memcpy(L, st->Mr, (size_t)my * my * sizeof *L);
    if (lce_dense_chol(my, L) != 0) {
        snprintf(err, errlen, "stability: the reduced mass matrix is not positive definite");
        return LCE_ELAPACK;
    }
    double *Wb = st->work2 + (size_t)my * my;   /* the w rows, my x m */
    for (int c = 0; c < m; c++)
        for (int a = 0; a < my; a++) IX(Wb, my, a, c) = IX(S, m, iw + a, c);
    for (int c = 0; c < m; c++)   /* the pencil's w rows: before M_r^{-1} */
        for (int a = 0; a < my; a++) IX(st->Ap, m, iw + a, c) = IX(Wb, my, a, c);
    lce_dense_chol_solve(my, L, Wb, m);
    for (int c = 0; c < m; c++)
        for (int a = 0; a < my; a++) IX(S, m, iw + a, c) = IX(Wb, my, a, c);
    /* field rows: (A_fields,q Z) y + A_fields,fields, divided by their B (1 or rho c_s) */
    for (int r = 0; r < nfld; r++) {
        const double bi = 1.0 / IX(st->Bfull, nf, st->in + r, st->in + r);
        for (int b = 0; b < my; b++) {
            double v = 0.0;
            for (int k = 0; k < nqf; k++) v += IX(A, nf, st->in + r, st->iq + k) * IX(st->Z, nqf, k, b);
            IX(S, m, ifl + r, b) = bi * v;
        }
        for (int c = 0; c < nfld; c++) IX(S, m, ifl + r, ifl + c) = bi * IX(A, nf, st->in + r, st->in + c);
    }
    (void)ncz;
    build_pencil(st);
    return rod_modes(st);
}

/* Whether the column of section i is mirror-symmetric (n_c and T against z -> -z). */
static int symmetric(const lce_stab *st, int i)
{
    const int nz = st->n_z;
    const double *n = st->nc + (size_t)i * nz, *T = st->T + (size_t)i * nz;
    for (int j = 0; j < nz; j++) {
        if (fabs(n[j] - n[nz - 1 - j]) > 1e-9) return 0;
        if (st->use_heat && fabs(T[j] - T[nz - 1 - j]) > 1e-9) return 0;
    }
    return 1;
}

/* Lit sections within GRAZE of grazing incidence, where J |cos(theta + alpha)| has its
 * kink.  Linearizable by the odd part (st->odd) when the section is dark with a
 * mirror-symmetric column and the beam carries no internal force: then a perturbation
 * dtheta lights the face it turns toward the light with J |s dtheta|, s = sin(theta +
 * alpha); the response of the odd part of the column (n_c(z) - n_c(-z), what kappa_s
 * sees) is linear in the signed J s dtheta, and equals that of the signed light entering
 * one face; the even part (|dtheta|) enters eps_bar alone, which without internal force
 * only stretches the straight element along its chord: no bending row, no angle, no
 * light sees it.  Entering one face with the signed intensity reproduces the odd part
 * and feeds a fictitious even part to eps_bar and the axial rows only, a one-way
 * coupling that moves no eigenvalue.  Any other grazing section: refused. */
static int grazing(lce_stab *st, char *err, size_t errlen)
{
    const lce_params *p = st->p;
    double fbig = 0.0;   /* the largest internal force (scaled) */
    for (int e = 0; e < st->n_s; e++) fbig = fmax(fbig, fmax(fabs(st->u[5 * e + 3]), fabs(st->u[5 * e + 4])));
    st->info.n_graze_odd = 0;
    memset(st->odd, 0, (size_t)st->n_cs);
    for (int i = 0; i < st->n_cs && p->J > 0.0; i++) {
        const double c = cos(st->th[i] + p->alpha);
        if (!(st->lit[i] > 0.0) || fabs(c) >= GRAZE) continue;
        if (fbig <= 1e-12 && st->Js[i] <= GRAZE * p->J && symmetric(st, i)) {
            st->odd[i] = 1;
            st->info.n_graze_odd++;
            continue;
        }
        const int e = i / st->nq;
        const double S = st->S[e] + st->xi[i % st->nq] * (st->S[e + 1] - st->S[e]);
        char why[600];
        snprintf(why, sizeof why, "stability: the light grazes the equilibrium at S = %.4g L "
                 "(|cos(theta + alpha)| = %.2g < %g, theta = %.6g rad), where the beam is %s: "
                 "J |cos(theta + alpha)| is not differentiable there and the linearization does "
                 "not apply; choose alpha away from pi/2 - theta (light along the straight beam: "
                 "alpha = pi/2, or within 5e-05 of it, taken as pi/2)", S / p->L, fabs(c), GRAZE,
                 st->th[i], fbig > 1e-12 ? "loaded" : "lit asymmetrically");
        return lce_params_key_error(p, "alpha", err, errlen, why);
    }
    return LCE_OK;
}

int lce_stab_linearize(lce_stab *st, char *err, size_t errlen)
{
    const lce_params *p = st->p;
    int rc;
    if (!st->have_steady) return LCE_EARG;
    if ((rc = grazing(st, err, errlen)) != LCE_OK) return rc;
    if (p->shadow && p->J > 0.0) {
        /* light.h: a beam whose cos(theta + alpha) keeps one sign along its length cannot
         * shade itself, and with a margin neither can its small perturbations: then the
         * lit shares are those of shadow = off.  Otherwise they depend on the shape,
         * which is not linearized. */
        const lce_rod *r = st->rod;
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i <= st->n_s; i++) {
            const double c = cos(r->theta[i] + p->alpha);
            lo = fmin(lo, c);
            hi = fmax(hi, c);
        }
        for (int i = 0; i < st->n_cs; i++) {
            const double c = cos(st->th[i] + p->alpha);
            lo = fmin(lo, c);
            hi = fmax(hi, c);
        }
        if (!(lo > GRAZE || hi < -GRAZE))
            return lce_params_key_error(p, "shadow", err, errlen,
                                        "stability: the lit face changes along the equilibrium shape, "
                                        "so the beam may shade itself, and the shading is not "
                                        "linearized; set shadow = off");
    }
    rc = stab_fields(st, st->th);
    if (rc == LCE_OK) rc = stab_assemble_full(st);
    if (rc != LCE_OK) {
        snprintf(err, errlen, "stability: the linearization failed (%s)", lce_strerror(rc));
        return rc;
    }
    return stab_reduce(st, err, errlen);
}
