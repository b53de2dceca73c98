/* stability.c -- the stability analysis (stability.h): life cycle, where it applies,
 * the sections, the eigenvalues of the reduced system and what their eigenvectors are
 * made of, and the leading eigenvalue tracked by inverse iteration.
 * The steady state: stability_steady.c; the linearization: stability_lin.c; the critical
 * value of a key: stability_find.c. */
#include "stability_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "heat.h"
#include "lce_alloc.h"
#include "light.h"
#include "mesh.h"
#include "photochem.h"

int lce_stab_applies(const lce_params *p, char *err, size_t errlen)
{
    const int lit = p->J > 0.0 && p->lit_to > p->lit_from;
    if (!p->inertia)
        return lce_params_key_error(p, "inertia", err, errlen,
                                    "stability: the quasi-static model (inertia = off) has no "
                                    "inertia and no oscillation to look for; set inertia = on");
    if (lit && p->pulse_on > 0.0 && p->pulse_off > 0.0)
        return lce_params_key_error(p, "pulse_off", err, errlen,
                                    "stability: pulsed light has no steady lit equilibrium to "
                                    "linearize about; set pulse_off = 0 (steady light)");
    if (lit && !p->decay && p->Gamma > 0.0)
        return lce_params_key_error(p, "decay", err, errlen,
                                    "stability: with decay = off n_c only grows under light "
                                    "(eq. 2 without n_c/tau) until the beam is fully bleached: "
                                    "no lit equilibrium; set decay = on (and tau)");
    if (lit && p->effects != LCE_FX_CHEMICAL && !(p->h_c > 0.0))
        return lce_params_key_error(p, "h_c", err, errlen,
                                    "stability: with h_c = 0 no heat leaves the beam and T grows "
                                    "without bound under light: no steady state");
    return LCE_OK;
}

void lce_stab_free(lce_stab *st)
{
    if (!st) return;
    lce_rod_free(st->rod);
    lce_sptri_free(st->hK);
    lce_dense_free(st->dn);
    double *a[] = {st->S, st->lit, st->hd, st->he, st->hbw, st->sne, st->snk, st->ste, st->stk,
                   st->th, st->Js, st->nc, st->T, st->eb, st->ks, st->u, st->K, st->M, st->C,
                   st->D, st->cdir, st->Pn, st->Hn, st->PJ, st->HJ, st->dJ, st->Afull,
                   st->Bfull, st->Z, st->Mr, st->Kr, st->Sred, st->Ap, st->Bp, st->pcs, st->omega,
                   st->phi, st->work, st->work2};
    for (size_t k = 0; k < sizeof a / sizeof *a; k++) lce_free(a[k]);
    lce_free(st->face);
    lce_free(st->odd);
    lce_free(st->qidx);
    lce_free(st->modes);
    lce_free(st);
}

/* The sections' lit shares, as split.c places them (the rod's xi in each element, the
 * element's quadrature share of the lit interval). */
static void place_sections(lce_stab *st)
{
    for (int e = 0; e < st->n_s; e++)
        for (int q = 0; q < st->nq; q++) {
            const double h = st->S[e + 1] - st->S[e];
            const double a = st->S[e] + h * q / st->nq, b = st->S[e] + h * (q + 1) / st->nq;
            st->lit[st->nq * e + q] = lce_light_lit_fraction(st->p, a, b);
        }
}

/* d eps_bar/d n_j, d kappa_s/d n_j and the same by T_j: lce_photo_strain is linear in
 * (n_c, T - T_0), so its answer to unit vectors is the derivative, to round-off. */
static int strain_weights(lce_stab *st)
{
    const lce_params *p = st->p;
    const int nz = st->n_z;
    double *n1 = lce_calloc(2 * (size_t)nz, sizeof(double)), *T1 = n1 + nz;
    if (!n1) return LCE_ENOMEM;
    for (int j = 0; j < nz; j++) {
        for (int k = 0; k < nz; k++) {
            n1[k] = k == j;
            T1[k] = p->T_0;
        }
        lce_photo_strain(p, 1, nz, n1, NULL, &st->sne[j], &st->snk[j]);
        st->ste[j] = st->stk[j] = 0.0;
        if (!st->use_heat) continue;
        for (int k = 0; k < nz; k++) n1[k] = 0.0;
        T1[j] += 1.0;
        lce_photo_strain(p, 1, nz, n1, T1, &st->ste[j], &st->stk[j]);
    }
    lce_free(n1);
    return LCE_OK;
}

/* The heat operator (heat.h) and its factors: K theta = bw .* H is the steady state. */
static int heat_setup(lce_stab *st)
{
    const int nz = st->n_z;
    lce_heat_operator(st->p, nz, st->hd, st->he, st->hbw);
    if (!(st->p->h_c > 0.0)) return LCE_OK;   /* K singular: only in the dark (applies) */
    memcpy(st->hK->d, st->hd, (size_t)nz * sizeof(double));
    if (nz > 1) memcpy(st->hK->e, st->he, (size_t)(nz - 1) * sizeof(double));
    return lce_sptri_factor(st->hK) == 0 ? LCE_OK : LCE_ELAPACK;
}

/* Sizes and index maps of the full and the reduced systems. */
static int size_systems(lce_stab *st)
{
    const int n = st->n_s, clamp_end = st->p->bc == LCE_BC_CLAMPED_CLAMPED;
    st->nqf = 0;
    for (int i = 1; i <= n - clamp_end; i++)
        for (int d = 0; d < 3; d++) st->qidx[st->nqf++] = 5 * i + d;
    const int ncz = st->n_cs * st->n_z;
    st->iq = 0;
    st->ifr = st->nqf;
    st->iv = st->ifr + 2 * n;
    st->in = st->iv + st->nqf;
    st->iT = st->in + ncz;
    st->nf = st->iT + (st->use_heat ? ncz : 0);
    st->my = st->nqf - n;
    st->m = 2 * st->my + ncz * (st->use_heat ? 2 : 1);
    return st->my > 0 ? LCE_OK : LCE_EARG;
}

static int alloc_arrays(lce_stab *st)
{
    const size_t n = (size_t)st->n_s, nz = (size_t)st->n_z, ncs = (size_t)st->n_cs;
    const size_t N = (size_t)st->N, ncz = ncs * nz;
    int ok = 1;
#define A(ptr, cnt) ok &= ((ptr) = lce_calloc((cnt), sizeof *(ptr))) != NULL
    A(st->S, n + 1); A(st->lit, ncs);
    A(st->hd, nz); A(st->he, nz); A(st->hbw, nz);
    A(st->sne, nz); A(st->snk, nz); A(st->ste, nz); A(st->stk, nz);
    A(st->th, ncs); A(st->Js, ncs); A(st->nc, ncz); A(st->T, ncz); A(st->eb, ncs); A(st->ks, ncs);
    A(st->u, N); A(st->face, ncs); A(st->odd, ncs);
    A(st->K, N * N); A(st->M, N * N); A(st->C, N * N); A(st->D, N * 2 * ncs); A(st->cdir, 2 * n);
    A(st->Pn, ncs * nz * nz); A(st->Hn, ncs * nz * nz); A(st->PJ, ncz); A(st->HJ, ncz); A(st->dJ, ncs);
    A(st->qidx, 3 * (n + 1));
#undef A
    return ok;
}

static int alloc_systems(lce_stab *st)
{
    const size_t nf = (size_t)st->nf, m = (size_t)st->m, my = (size_t)st->my;
    const size_t big = nf > m ? nf : m, nqf = (size_t)st->nqf;
    int ok = 1;
#define A(ptr, cnt) ok &= ((ptr) = lce_calloc((cnt), sizeof *(ptr))) != NULL
    A(st->Afull, nf * nf); A(st->Bfull, nf * nf); A(st->Z, nqf * my); A(st->Mr, my * my);
    A(st->Kr, my * my); A(st->Sred, m * m); A(st->omega, my); A(st->phi, my * my);
    A(st->Ap, m * m); A(st->Bp, m * m); A(st->pcs, m);
    A(st->work, big * big + 4 * big); A(st->work2, big * big + 4 * big); A(st->modes, m);
#undef A
    st->dn = lce_dense_alloc((int)big);
    return ok && st->dn;
}

lce_stab *lce_stab_alloc(const lce_params *p, int *rc)
{
    int why = LCE_ENOMEM;
    lce_stab *st = lce_calloc(1, sizeof *st);
    if (!st) goto fail;
    st->p = p;
    st->prod = *p;
    st->prod.inertia = 0;       /* the equilibrium: quasi-static Newton on the same element */
    st->prod.tip_angle0 = 0.0;  /* from the straight beam */
    st->n_s = p->n_s;
    st->n_z = p->n_z;
    st->use_heat = p->effects != LCE_FX_CHEMICAL;
    st->nq = p->quad_s == 2 ? 2 : 1;
    st->n_cs = st->nq * st->n_s;
    st->N = 5 * st->n_s + 3;
    if (!alloc_arrays(st)) goto fail;
    if (lce_mesh_build(p, st->S) != LCE_OK) { why = LCE_EARG; goto fail; }
    if (!(st->rod = lce_rod_alloc(&st->prod, st->S, st->n_s, &why))) goto fail;
    if (lce_rod_set_method(st->rod, LCE_ROD_STATIC) != LCE_OK || st->rod->nq != st->nq) {
        why = LCE_EARG;
        goto fail;
    }
    st->xi[0] = st->rod->xi[0];
    st->xi[1] = st->rod->xi[1];
    st->t_s = lce_rod_time_scale(st->rod);
    why = LCE_ENOMEM;
    if (strain_weights(st) != LCE_OK) goto fail;
    if (!(st->hK = lce_sptri_alloc(st->n_z))) goto fail;
    if (heat_setup(st) != LCE_OK) { why = LCE_EARG; goto fail; }
    place_sections(st);
    if (size_systems(st) != LCE_OK) { why = LCE_EARG; goto fail; }
    if (!alloc_systems(st)) goto fail;
    st->info.n_full = st->nf;
    st->info.n_reduced = st->m;
    if (rc) *rc = LCE_OK;
    return st;
fail:
    lce_stab_free(st);
    if (rc) *rc = why;
    return NULL;
}

/* ---- eigenvalues and modes ---------------------------------------------------------- */

static double cabs2(double re, double im) { return re * re + im * im; }

void stab_describe(const lce_stab *st, const double *x, double re, double im, lce_stab_mode *md)
{
    const lce_params *p = st->p;
    const int n = st->n_s, my = st->my, nz = st->n_z, ncs = st->n_cs;
    double *q = st->work2;   /* q = Z y, complex (pairs) */
    for (int a = 0; a < st->nqf; a++) {
        double sr = 0.0, si = 0.0;
        for (int b = 0; b < my; b++) {
            const double z = st->Z[a + (size_t)st->nqf * b];
            sr += z * x[2 * b];
            si += z * x[2 * b + 1];
        }
        q[2 * a] = sr;
        q[2 * a + 1] = si;
    }
    /* the perturbation of node slot k (0 for clamped) */
    double *du = q + 2 * st->nqf;
    memset(du, 0, 2 * (size_t)st->N * sizeof *du);
    for (int a = 0; a < st->nqf; a++) {
        du[2 * st->qidx[a]] = q[2 * a];
        du[2 * st->qidx[a] + 1] = q[2 * a + 1];
    }
    double er = 0.0, ep = 0.0, eh = 0.0;
    for (int e = 0; e < n; e++) {
        const double Se = st->S[e + 1] - st->S[e], dsc = Se / p->L;
        const double *c = st->cdir + 2 * e;
        const int a = 5 * e, b = a + 5;
        /* axial strain ~ c . d(dr)/dS, bending strain h/2 d(kappa) */
        const double axr = (c[0] * (du[2 * b] - du[2 * a]) + c[1] * (du[2 * b + 2] - du[2 * a + 2])) / dsc;
        const double axi = (c[0] * (du[2 * b + 1] - du[2 * a + 1]) + c[1] * (du[2 * b + 3] - du[2 * a + 3])) / dsc;
        const double kr = 0.5 * p->h * (du[2 * (b + 2)] - du[2 * (a + 2)]) / Se;
        const double ki = 0.5 * p->h * (du[2 * (b + 2) + 1] - du[2 * (a + 2) + 1]) / Se;
        er += dsc * (cabs2(axr, axi) + cabs2(kr, ki));
    }
    for (int i = 0; i < ncs; i++) {
        const int e = i / st->nq;
        const double w = (st->S[e + 1] - st->S[e]) / (p->L * st->nq * nz);
        for (int j = 0; j < nz; j++) {
            const double *xn = x + 2 * (2 * my + (size_t)i * nz + j);
            ep += w * p->C_ch * p->C_ch * cabs2(xn[0], xn[1]);
            if (st->use_heat) {
                const double *xT = xn + 2 * (size_t)ncs * nz;
                eh += w * p->C_th * p->C_th * cabs2(xT[0], xT[1]);
            }
        }
    }
    const double tot = er + ep + eh;
    md->re = re;
    md->im = im;
    md->share_rod = tot > 0.0 ? er / tot : 0.0;
    md->share_photo = tot > 0.0 ? ep / tot : 0.0;
    md->share_heat = tot > 0.0 ? eh / tot : 0.0;
    /* modal coordinates phi^T M_r y: the rod's own mode with the largest one */
    double best = 0.0;
    md->rod_mode = 0;
    for (int k = 0; k < my && md->share_rod > 1e-14; k++) {
        double ar = 0.0, ai = 0.0;
        for (int a = 0; a < my; a++) {
            double mp = 0.0;
            for (int b = 0; b < my; b++) mp += st->Mr[b + (size_t)my * a] * st->phi[b + (size_t)my * k];
            ar += mp * x[2 * a];
            ai += mp * x[2 * a + 1];
        }
        if (cabs2(ar, ai) > best) {
            best = cabs2(ar, ai);
            md->rod_mode = k + 1;
        }
    }
}

typedef struct { double re, im; int col; } eig_ref;

static int cmp_eig(const void *a, const void *b)
{
    const eig_ref *x = a, *y = b;
    if (x->re != y->re) return x->re < y->re ? 1 : -1;
    return x->col - y->col;
}

int lce_stab_eigen(lce_stab *st, int nvec, int npolish)
{
    const int m = st->m;
    memcpy(st->work, st->Sred, (size_t)m * (size_t)m * sizeof(double));
    if (lce_dense_eig(st->dn, m, st->work, nvec > 0) != 0) return LCE_ELAPACK;
    eig_ref *ref = (eig_ref *)(void *)st->work;   /* A is spent: reuse its space */
    int k = 0;
    for (int i = 0; i < m; i++) {
        if (st->dn->wi[i] < 0.0) continue;
        ref[k].re = st->dn->wr[i];
        ref[k].im = st->dn->wi[i];
        ref[k].col = i;
        k++;
    }
    qsort(ref, (size_t)k, sizeof *ref, cmp_eig);
    for (int i = 0; i < k; i++) {
        lce_stab_mode *md = &st->modes[i];
        memset(md, 0, sizeof *md);
        md->re = ref[i].re;
        md->im = ref[i].im;
        if (i >= nvec) continue;
        /* the complex eigenvector from LAPACK's real storage */
        double *v = st->work2 + (size_t)st->N * 4 + 4 * (size_t)st->nqf;   /* clear of describe's */
        const double *vr = st->dn->vr + (size_t)m * ref[i].col;
        for (int a = 0; a < m; a++) {
            v[2 * a] = vr[a];
            v[2 * a + 1] = ref[i].im > 0.0 ? vr[a + m] : 0.0;
        }
        stab_describe(st, v, md->re, md->im, md);
    }
    /* dgeev's backward error is relative to |S| (~ omega_max^2 of the rotary and axial
     * modes, through M_r^{-1}): the slow eigenvalues carry eps |S| / omega_1 (1e-6 relative
     * on 16 elements, 1e-4 on 128 with Kelvin-Voigt damping).  Inverse iteration on the
     * pencil about each of the leading ones (lce_stab_track) polishes them to the accuracy
     * of K_r, C_r, M_r (to 1e-10 the full unreduced pencil's: docs/stability.md); accepted
     * where it lands nearer to dgeev's value than half the distance to any other of them
     * (the same eigenvalue).  A cluster (another within 1e-6 relative: the dark beam's n_c
     * layers all at -1/tau) cannot be told apart that way: left as dgeev has it, not
     * counted in npolish.  They stay in the order of dgeev's real parts. */
    for (int i = 0, np = 0; i < k && np < npolish; i++) {
        lce_stab_mode *md = &st->modes[i], pm;
        const double mag = sqrt(md->re * md->re + md->im * md->im), d = 1e-6 * (1.0 + mag);
        double gap = INFINITY;
        int same = 0;   /* dgeev's values equal to md's: md's own, and any exact repeats */
        for (int j = 0; j < m; j++) {
            const double g = sqrt(cabs2(st->dn->wr[j] - md->re, st->dn->wi[j] - md->im));
            if (g > 0.0) gap = fmin(gap, g);
            else same++;
        }
        if (same > 1 || gap <= 1e-6 * (1.0 + mag)) continue;
        np++;
        if (lce_stab_track(st, md->re + d, md->im + d, &pm) != LCE_OK) continue;
        const double moved = sqrt(cabs2(pm.re - md->re, pm.im - md->im));
        if (moved <= 1e-2 * (1.0 + mag) && moved < 0.5 * gap) *md = pm;
    }
    st->n_modes = st->info.n_modes = k;
    return LCE_OK;
}

/* Inverse iteration on the pencil (stability_lin.c: B x' = A x, equilibrated; not on
 * the explicit S, whose slow eigenvalues carry eps |S| / omega_1): x <- (A - s B)^{-1} B x
 * scaled by its largest entry; the eigenvalue from the growth of that entry.  One
 * refactor at the estimate if the first shift converges slowly.  The eigenvector leaves
 * in work in the reduced unknowns (pcs .* x_p). */
int lce_stab_track(lce_stab *st, double sr, double si, lce_stab_mode *out)
{
    const int m = st->m;
    double *x = st->work, *bx = st->work + 2 * (size_t)m, lr = sr, li = si;
    for (int a = 0; a < m; a++) {   /* a fixed start touching every component */
        x[2 * a] = 1.0 + 0.01 * (a % 7);
        x[2 * a + 1] = 0.1 * (a % 3);
    }
    int converged = 0;
    for (int fac = 0; fac < 3 && !converged; fac++) {
        const double s_r = fac ? lr : sr, s_i = fac ? li : si;
        if (lce_dense_zpencil(st->dn, m, st->Ap, st->Bp, s_r, s_i) != 0) return LCE_ELAPACK;
        double prev_r = INFINITY, prev_i = INFINITY;
        for (int it = 0; it < 12; it++) {
            int k = 0;
            for (int a = 1; a < m; a++)
                if (cabs2(x[2 * a], x[2 * a + 1]) > cabs2(x[2 * k], x[2 * k + 1])) k = a;
            const double xr = x[2 * k], xi = x[2 * k + 1], xx = cabs2(xr, xi);
            for (int a = 0; a < m; a++) {   /* normalize: x_k = 1 */
                const double r = x[2 * a], i = x[2 * a + 1];
                x[2 * a] = (r * xr + i * xi) / xx;
                x[2 * a + 1] = (i * xr - r * xi) / xx;
            }
            for (int a = 0; a < m; a++) bx[2 * a] = bx[2 * a + 1] = 0.0;
            for (int b = 0; b < m; b++)   /* B x */
                for (int a = 0; a < m; a++) {
                    const double v = st->Bp[a + (size_t)m * b];
                    bx[2 * a] += v * x[2 * b];
                    bx[2 * a + 1] += v * x[2 * b + 1];
                }
            if (lce_dense_zsolve(st->dn, m, bx) != 0) return LCE_ELAPACK;
            memcpy(x, bx, 2 * (size_t)m * sizeof *x);
            const double mr = x[2 * k], mi = x[2 * k + 1], mm = cabs2(mr, mi);
            if (!(mm > 0.0) || !isfinite(mm)) return LCE_ENEWTON;
            lr = s_r + mr / mm;     /* s + 1/mu */
            li = s_i - mi / mm;
            const double dl = sqrt(cabs2(lr - prev_r, li - prev_i));
            prev_r = lr;
            prev_i = li;
            if (dl <= 1e-11 * fmax(1.0, sqrt(cabs2(lr, li)))) { converged = 1; break; }
        }
    }
    if (!converged) return LCE_ENEWTON;
    /* the eigenvector in the reduced unknowns; the pair's upper member */
    for (int a = 0; a < m; a++) {
        x[2 * a] *= st->pcs[a];
        x[2 * a + 1] *= li < 0.0 ? -st->pcs[a] : st->pcs[a];
    }
    stab_describe(st, x, lr, fabs(li), out);
    return LCE_OK;
}

int lce_stab_full_vector(lce_stab *st, double sr, double si, double *xr, double *xi,
                         lce_stab_mode *md)
{
    int rc = lce_stab_track(st, sr, si, md);   /* leaves the reduced vector in work */
    if (rc != LCE_OK) return rc;
    const double *x = st->work;
    const int my = st->my, nqf = st->nqf, nfld = st->nf - st->in;
    memset(xr, 0, (size_t)st->nf * sizeof *xr);
    memset(xi, 0, (size_t)st->nf * sizeof *xi);
    for (int a = 0; a < nqf; a++)
        for (int b = 0; b < my; b++) {
            const double z = st->Z[a + (size_t)nqf * b];
            xr[st->iq + a] += z * x[2 * b];
            xi[st->iq + a] += z * x[2 * b + 1];
            xr[st->iv + a] += z * x[2 * (my + b)];
            xi[st->iv + a] += z * x[2 * (my + b) + 1];
        }
    for (int c = 0; c < nfld; c++) {
        xr[st->in + c] = x[2 * (2 * my + c)];
        xi[st->in + c] = x[2 * (2 * my + c) + 1];
    }
    return LCE_OK;
}

const lce_stab_info *lce_stab_get_info(const lce_stab *st) { return &st->info; }
const lce_stab_mode *lce_stab_modes(const lce_stab *st) { return st->modes; }

const double *lce_stab_rod_omega(const lce_stab *st, int *n)
{
    if (n) *n = st->my;
    return st->omega;
}

const double *lce_stab_theta(const lce_stab *st, int *n_cs)
{
    if (n_cs) *n_cs = st->n_cs;
    return st->th;
}

const double *lce_stab_reduced(const lce_stab *st) { return st->Sred; }
