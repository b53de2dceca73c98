/* photochem.c -- light attenuation and cis fraction through the thickness of every
 * cross-section: Beer-Lambert (eq. 5), the cis kinetics (eq. 2), the heat source
 * (eq. 4) and the spontaneous strain moments (eqs. 1, 10, 11).
 *
 * Layers j = 0..n_z-1 of thickness dz (j = 0 bottom); n_c is a layer average, constant
 * within the layer, so J decays exactly exponentially across a layer (eq. 5):
 *   J_out = J_in e^{-a_j},  a_j = (dz/d)(1 - n_c,j)   (optical thickness of the layer),
 *   layer average J = (J_in - J_out)/a_j,   int_layer n_t J dz = d (J_in - J_out).
 *
 * decay = off (all scenes): with u = 1 - n_c, x = depth from the lit face and the optical
 * depth U(x) = (1/d) int_0^x u, eqs. (2) and (5) give dU/dt = -Gamma J0 (1 - e^{-U})
 * pointwise in x, hence EXACTLY
 *   e^{U(x,t+dt)} - 1 = (e^{U(x,t)} - 1) q,   q = exp(-Gamma int J0 dt).
 * U at the layer interfaces is a cumulative sum of the a_j (exact for layer averages), so
 * the update of the layer averages is exact in z and, for constant J0, in t.  In
 * multiplicative form, with m_j = e^{a_j} - 1 and r_k = q e^{U_k}/e^{U'_k} (r_0 = q):
 *   m'_j = r_k m_j,   r_{k+1} = r_k (1 + m_j)/(1 + r_k m_j),
 *   a_j - a'_j = log1p(m_j s_k/(1 + r_k m_j)),  s_k = 1 - r_k, s_{k+1} = s_k/(1 + r_k m_j),
 * one log1p and one division per layer, no cancellation (m is cached between steps).
 * int J0 dt over the step is the trapezoid dt (Jsurf0 + Jsurf1)/2 (second order when the
 * entering intensity varies with theta).  If the lit face flips within the step, the
 * signed intensity (+Jsurf on top, -Jsurf below) is taken linear over the step: face0
 * receives the triangle before its zero, dt Jsurf0 w/2 with w = Jsurf0/(Jsurf0 + Jsurf1),
 * and then face1 the rest, dt Jsurf1 (1 - w)/2 (exact for a linear c(t), O(dt^3) per step).
 * Heat source, exact for the computed n_c: dU/dt = -Gamma J0 + Gamma J0 e^{-U} gives
 * int int_layer n_t J dz dt = (d/Gamma)(a_j - a'_j), i.e. H_j = zeta (n_c' - n_c)/(Gamma dt)
 * (every absorbed photon makes one cis).  Gamma = 0: n_c frozen, H from the fixed profile.
 * No relaxation with decay = off, so no indirect heating either.
 *
 * decay = on: the analytic update of eq. (2) with J frozen over the step,
 *   n_c(t+dt) = n_eq + (n_c - n_eq) exp(-(Gamma J + 1/tau) dt),  n_eq = Gamma J/(Gamma J + 1/tau),
 * with J the layer-average intensity, the trapezoid of J at both ends of the step
 * (predictor: J at the start; one corrector with J from the predicted end state), which is
 * second order in dt; at a flip of the lit face the two triangles as above.  H (eq. 4) is the trapezoid of zeta d (J_in - J_out)/dz plus the
 * indirect term (U - Delta) n_c/tau.
 *
 * Strain moments (eqs. 1, 10, 11): <eps_p> = mean_j eps_j is exact for layer averages.
 * The first moment with layer-constant values, sum_j z_j eps_j dz, misses the slope inside
 * the layers (for a linear profile it is short by exactly 1/n_z^2 = 0.4% at n_z = 16).
 * Instead, by parts, int z eps dz = (h/2) F(h/2) - int F dz with F = int eps, which the
 * layer averages give exactly at the interfaces, and Gregory's end-corrected trapezoid for
 * int F dz (lce_photo_strain): exact for polynomial profiles up to degree 4, order ~6 on the
 * bleaching profile (2-6e-7 relative at n_z = 8, 1e-10 at 32; test_photochem).  The
 * slope-corrected midpoint rule it replaces was 1e-5 at n_z = 8 and converged irregularly.
 */
#include "photochem.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"
#include "lce_assert.h"

lce_photo *lce_photo_alloc(const lce_params *p, int n_cs, int *rc)
{
    if (rc) *rc = LCE_EARG;
    if (!p || n_cs < 1 || p->n_z < 1 || !(p->h > 0.0) || !(p->d > 0.0)) return NULL;
    if (rc) *rc = LCE_ENOMEM;
    lce_photo *ph = lce_calloc(1, sizeof *ph);
    if (!ph) return NULL;
    size_t n = (size_t)n_cs * (size_t)p->n_z;
    ph->n_cs = n_cs;
    ph->n_z = p->n_z;
    ph->dz = p->h / p->n_z;
    ph->p = p;
    ph->nc0 = lce_calloc(n, sizeof(double));
    ph->nc = lce_calloc(n, sizeof(double));
    ph->J = lce_calloc(n, sizeof(double));
    ph->H = lce_calloc(n, sizeof(double));
    ph->H1 = lce_calloc(n, sizeof(double));
    ph->m0 = lce_calloc(n, sizeof(double));
    ph->m = lce_calloc(n, sizeof(double));
    ph->mtag0 = lce_calloc(n, sizeof(double));
    ph->scratch = lce_calloc(5 * (size_t)p->n_z, sizeof(double));
    if (!ph->nc0 || !ph->nc || !ph->J || !ph->H || !ph->H1 || !ph->m0 || !ph->m || !ph->mtag0 ||
        !ph->scratch) {
        lce_photo_free(ph);
        return NULL;
    }
    /* n_c = 0 everywhere (docs/keys.md, initial state); the cache then holds expm1(dz/d). */
    double m_fresh = expm1(ph->dz / p->d);
    for (size_t k = 0; k < n; k++) {
        ph->m0[k] = ph->m[k] = m_fresh;
        ph->mtag0[k] = 0.0;
    }
    if (rc) *rc = LCE_OK;
    return ph;
}

void lce_photo_free(lce_photo *ph)
{
    if (!ph) return;
    lce_free(ph->nc0);
    lce_free(ph->nc);
    lce_free(ph->J);
    lce_free(ph->H);
    lce_free(ph->H1);
    lce_free(ph->m0);
    lce_free(ph->m);
    lce_free(ph->mtag0);
    lce_free(ph->scratch);
    lce_free(ph);
}

/* A flip of the lit face within the step: with the signed intensity (+Jsurf on top,
 * -Jsurf below) linear in t from j0 (old face) to -j1 (new face), the share of the step
 * before its zero. */
static inline double flip_share(double j0, double j1)
{
    double tot = j0 + j1;
    return tot > 0.0 ? j0 / tot : 0.5;
}

/* Layer order from the lit face: k-th layer below face +1 (top) is n_z-1-k. */
static inline int first_layer(int face, int n_z) { return face > 0 ? n_z - 1 : 0; }
static inline int layer_step(int face) { return face > 0 ? -1 : 1; }

/* ---- decay = off: exact update ------------------------------------------------------ */

/* Expose one column (optical thicknesses a[], factors m[] = expm1(a)) to the fluence
 * E = Gamma int J0 dt entering through `face`: exact update of eq. (2) with (5). */
static void expose_exact(int n_z, int face, double E, double *a, double *m)
{
    double r = exp(-E), s = -expm1(-E);
    int j = first_layer(face, n_z), dj = layer_step(face);
    for (int k = 0; k < n_z; k++, j += dj) {
        double rm = r * m[j];
        double inv = 1.0 / (1.0 + rm);
        double da = log1p(m[j] * s * inv);   /* a_j - a'_j >= 0 */
        double an = a[j] - da;
        a[j] = an > 0.0 ? an : 0.0;
        r *= (1.0 + m[j]) * inv;
        s *= inv;
        m[j] = rm;
    }
}

/* Gamma = 0: the profile is frozen; add zeta d (J_in - J_out)/dz for the mean entering
 * intensity jm over the layers (H += ...). */
static void absorb_frozen(int n_z, int face, double jm, double zd_dz, const double *m, double *H)
{
    double D = 1.0; /* e^{U_k} at the layer's entry interface */
    int j = first_layer(face, n_z), dj = layer_step(face);
    for (int k = 0; k < n_z; k++, j += dj) {
        double Dn = D * (1.0 + m[j]);
        H[j] += zd_dz * jm * m[j] / Dn;   /* J_in - J_out = J0 (1/D - 1/Dn) */
        D = Dn;
    }
}

/* Layer-average J for the entering intensity j0 through `face`: J0 e^{-U_k} (1-e^{-a})/a. */
static void layer_average_J(int n_z, int face, double j0, const double *a, const double *m,
                            double *J)
{
    double D = 1.0;
    int j = first_layer(face, n_z), dj = layer_step(face);
    for (int k = 0; k < n_z; k++, j += dj) {
        double Dn = D * (1.0 + m[j]);
        J[j] = a[j] > 0.0 ? j0 * m[j] / (Dn * a[j]) : j0 / D;
        D = Dn;
    }
}

static int step_exact(lce_photo *ph, double dt, const double *Jsurf0, const signed char *face0,
                      const double *Jsurf1, const signed char *face1)
{
    const lce_params *p = ph->p;
    const int n_z = ph->n_z;
    const double c = ph->dz / p->d;             /* a = c (1 - n_c) */
    const double G = p->Gamma;
    const double zd_dz = p->zeta * p->d / ph->dz, zeta = p->zeta;
    double *a = ph->scratch, *a_in = ph->scratch + n_z;
    for (int i = 0; i < ph->n_cs; i++) {
        const double *n0 = ph->nc0 + (size_t)i * n_z;
        double *m0 = ph->m0 + (size_t)i * n_z, *tag = ph->mtag0 + (size_t)i * n_z;
        double *n1 = ph->nc + (size_t)i * n_z, *m = ph->m + (size_t)i * n_z;
        double *H = ph->H + (size_t)i * n_z, *J = ph->J + (size_t)i * n_z;
        double *H1 = ph->H1 + (size_t)i * n_z;
        for (int j = 0; j < n_z; j++) {
            a[j] = a_in[j] = c * (1.0 - n0[j]);
            if (tag[j] != n0[j]) {     /* nc0 written by the caller: refresh the cache */
                m0[j] = expm1(a[j]);
                tag[j] = n0[j];
            }
            m[j] = m0[j];
            H[j] = 0.0;
        }
        /* Fluence (trapezoid), split between the faces if the lit face flips. */
        if (!isfinite(Jsurf0[i]) || !isfinite(Jsurf1[i])) return LCE_ENAN;
        int f0 = face0[i] > 0 ? 1 : -1, f1 = face1[i] > 0 ? 1 : -1;
        double phi0 = 0.5 * dt * Jsurf0[i], phi1 = 0.5 * dt * Jsurf1[i];  /* [J/m^2] */
        int nexp = (f0 == f1) ? 1 : 2;
        if (nexp == 2) {
            /* signed intensity linear in t, zero at the fraction w of the step: each face
             * gets its triangle, dt Jsurf w/2 and dt Jsurf1 (1-w)/2 (O(dt^3) per step) */
            double w = flip_share(Jsurf0[i], Jsurf1[i]);
            phi0 *= w;
            phi1 *= 1.0 - w;
        }
        int fe[2] = {f0, f1};
        double phie[2] = {f0 == f1 ? phi0 + phi1 : phi0, phi1};
        for (int e = 0; e < nexp; e++) {
            if (!(phie[e] > 0.0)) continue;
            if (G > 0.0) expose_exact(n_z, fe[e], G * phie[e], a, m);
            else absorb_frozen(n_z, fe[e], phie[e] / dt, zd_dz, m, H);
        }
        double hs = (G > 0.0) ? zd_dz / (G * dt) : 0.0;   /* H = zeta d (a - a')/(Gamma dt dz) */
        double chk = 0.0;
        for (int j = 0; j < n_z; j++) {
            n1[j] = 1.0 - a[j] / c;
            if (G > 0.0) H[j] = hs * (a_in[j] - a[j]);
            chk += n1[j] + H[j];
        }
        layer_average_J(n_z, f1, Jsurf1[i], a, m, J);   /* J at the end of the step */
        /* eq. (4) at t + dt: n_c is uniform in a layer, so <n_t J> = (1 - n_c) J there */
        for (int j = 0; j < n_z; j++) H1[j] = zeta * (1.0 - n1[j]) * J[j];
        if (!isfinite(chk)) return LCE_ENAN;
    }
    return LCE_OK;
}

/* ---- decay = on: analytic update with the trapezoid of J ------------------------------ */

/* Beer-Lambert through a column of n_c: layer averages Jl and absorbed J_in - J_out (Ja). */
static void beer_lambert(int n_z, int face, double j0, double c, const double *nc, double *Jl,
                         double *Ja)
{
    double Jin = j0;
    int j = first_layer(face, n_z), dj = layer_step(face);
    for (int k = 0; k < n_z; k++, j += dj) {
        double a = c * (1.0 - nc[j]);
        double em = -expm1(-a);          /* 1 - e^{-a} */
        Ja[j] = Jin * em;
        Jl[j] = a > 0.0 ? Ja[j] / a : Jin;
        Jin -= Ja[j];
    }
}

/* eq. (2) with J frozen: n = n0 + (n_eq - n0)(1 - e^{-lambda dt}). */
static void relax(int n_z, double G, double inv_tau, double dt, const double *n0, const double *J,
                  double *n)
{
    for (int j = 0; j < n_z; j++) {
        double gj = G * J[j], lam = gj + inv_tau;
        n[j] = lam > 0.0 ? n0[j] + (gj / lam - n0[j]) * (-expm1(-lam * dt)) : n0[j];
    }
}

static int step_decay(lce_photo *ph, double dt, const double *Jsurf0, const signed char *face0,
                      const double *Jsurf1, const signed char *face1)
{
    const lce_params *p = ph->p;
    const int n_z = ph->n_z;
    const double c = ph->dz / p->d, G = p->Gamma, inv_tau = 1.0 / p->tau;
    const double zd_dz = p->zeta * p->d / ph->dz, umd = p->U_minus_Delta;
    double *Jl0 = ph->scratch, *Ja0 = Jl0 + n_z, *Jl1 = Ja0 + n_z, *Ja1 = Jl1 + n_z;
    double *Jm = Ja1 + n_z;
    for (int i = 0; i < ph->n_cs; i++) {
        const double *n0 = ph->nc0 + (size_t)i * n_z;
        double *n1 = ph->nc + (size_t)i * n_z, *H = ph->H + (size_t)i * n_z;
        double *J = ph->J + (size_t)i * n_z, *H1 = ph->H1 + (size_t)i * n_z;
        if (!isfinite(Jsurf0[i]) || !isfinite(Jsurf1[i])) return LCE_ENAN;
        int f0 = face0[i] > 0 ? 1 : -1, f1 = face1[i] > 0 ? 1 : -1;
        /* trapezoid weights; at a flip of the lit face the triangles of the linear
         * signed intensity (as in step_exact): w0 = w, w1 = 1 - w */
        double w0 = 0.5, w1 = 0.5;
        if (f0 != f1) {
            double w = flip_share(Jsurf0[i], Jsurf1[i]);
            w0 = 0.5 * w;
            w1 = 0.5 * (1.0 - w);
        }
        beer_lambert(n_z, f0, Jsurf0[i], c, n0, Jl0, Ja0);
        relax(n_z, G, inv_tau, dt, n0, Jl0, n1);                     /* predictor */
        beer_lambert(n_z, f1, Jsurf1[i], c, n1, Jl1, Ja1);
        for (int j = 0; j < n_z; j++) Jm[j] = w0 * Jl0[j] + w1 * Jl1[j];
        relax(n_z, G, inv_tau, dt, n0, Jm, n1);                      /* corrector */
        beer_lambert(n_z, f1, Jsurf1[i], c, n1, J, Ja1);             /* end state */
        double chk = 0.0;
        for (int j = 0; j < n_z; j++) {
            H[j] = zd_dz * (w0 * Ja0[j] + w1 * Ja1[j]) + umd * 0.5 * (n0[j] + n1[j]) * inv_tau;
            H1[j] = zd_dz * Ja1[j] + umd * n1[j] * inv_tau;             /* eq. (4) at t + dt */
            chk += n1[j] + H[j];
        }
        if (!isfinite(chk)) return LCE_ENAN;
    }
    return LCE_OK;
}

int lce_photo_step(lce_photo *ph, double dt, const double *Jsurf0, const signed char *face0,
                   const double *Jsurf1, const signed char *face1)
{
    if (!(dt > 0.0) || !isfinite(dt)) return LCE_EARG;
    /* decay = off drops n_c/tau of eq. (2) (and the indirect heating of eq. 4): since
     * dn_c/dt >= -n_c/tau, that lowers n_c by at most t_end/tau relative over a run;
     * a bound on what that changes is carried along the run (split_decay.c), which warns
     * where it exceeds the target. */
    return ph->p->decay ? step_decay(ph, dt, Jsurf0, face0, Jsurf1, face1)
                        : step_exact(ph, dt, Jsurf0, face0, Jsurf1, face1);
}

void lce_photo_accept(lce_photo *ph)
{
    size_t n = (size_t)ph->n_cs * (size_t)ph->n_z;
    memcpy(ph->nc0, ph->nc, n * sizeof(double));
    if (!ph->p->decay) {
        memcpy(ph->m0, ph->m, n * sizeof(double));
        memcpy(ph->mtag0, ph->nc, n * sizeof(double));
    }
    /* decay = on keeps no cache: the stale tags make step_exact refresh it if needed. */
}

double lce_photo_max_rate(const lce_photo *ph, double dt)
{
    const size_t n = (size_t)ph->n_cs * (size_t)ph->n_z;
    double m = 0.0;
    for (size_t k = 0; k < n; k++) m = fmax(m, fabs(ph->nc[k] - ph->nc0[k]));
    return dt > 0.0 ? m / dt : 0.0;
}

/* Strain moments, eqs. (10)-(11).  The first moment M = int z eps dz from layer averages
 * (layer j on [-h/2 + j dz, -h/2 + (j+1) dz]), by parts with F(z) = int_{-h/2}^z eps, which
 * the averages give exactly at the interfaces (F_k = dz sum_{j<k} eps_j):
 *   M = (h/2) F_N - int F dz,
 * int F dz by Gregory's rule, the trapezoid plus end corrections with the differences of F
 * up to order K = min(4, N) (exact for F of degree K + 1, error O(dz^(K+2)) for smooth F).
 * The trapezoid part alone is the midpoint moment sum_j z_j eps_j dz; with eps taken about
 * its mean (F_N = 0) the corrections collapse to the first and last K layers:
 *   M = sum_j z_j eps_j dz - dz^2 sum_{i=1..K} c_i (P_i - Q_i),
 *   P_i = sum_{j<i} (eps_j - mean),  Q_i = sum_{j>=N-i} (eps_j - mean),
 * c_i = (-1)^i sum_{k=i..K} G_k binom(k, i) with Gregory's G_k = -1/12, -1/24, -19/720,
 * -3/160. */
static void gregory_weights(int K, double *c)
{
    static const double G[5] = {0.0, -1.0 / 12, -1.0 / 24, -19.0 / 720, -3.0 / 160};
    static const double B[5][5] = {{1}, {1, 1}, {1, 2, 1}, {1, 3, 3, 1}, {1, 4, 6, 4, 1}};
    for (int i = 1; i <= K; i++) {
        double v = 0.0;
        for (int k = i; k <= K; k++) v += G[k] * B[k][i];
        c[i] = (i % 2) ? -v : v;
    }
}

void lce_photo_strain(const lce_params *p, int n_cs, int n_z, const double *nc,
                      const double *T, double *eps_bar, double *kappa_s)
{
    const double h = p->h, dz = h / n_z;
    const double cch = (p->effects == LCE_FX_THERMAL) ? 0.0 : p->C_ch;
    const int thermal = (p->effects != LCE_FX_CHEMICAL) && T != NULL;
    const double cth = thermal ? p->C_th : 0.0;
    const double T_0 = p->T_0;   /* eq. (1): strain-free temperature */
    const int K = n_z < 4 ? n_z : 4;
    LCE_ASSERT(n_z >= 1);
    double c[5];
    gregory_weights(K, c);
    for (int i = 0; i < n_cs; i++) {
        const double *n = nc + (size_t)i * n_z;
        const double *Ti = thermal ? T + (size_t)i * n_z : NULL;
#define EPS(j) (-cch * n[(j)] - (Ti ? cth * (Ti[(j)] - T_0) : 0.0))   /* eq. (1) */
        double s0 = 0.0, s1 = 0.0;
        for (int j = 0; j < n_z; j++) {
            const double e = EPS(j);
            s0 += e;
            s1 += (-0.5 * h + (j + 0.5) * dz) * e;
        }
        const double mean = s0 / n_z;
        double P = 0.0, Q = 0.0, corr = 0.0;
        for (int k = 1; k <= K; k++) {
            P += EPS(k - 1) - mean;
            Q += EPS(n_z - k) - mean;
            corr += c[k] * (P - Q);
        }
#undef EPS
        eps_bar[i] = mean;                                                   /* eq. (10) */
        kappa_s[i] = -12.0 / (h * h * h) * (s1 * dz - dz * dz * corr);       /* eq. (11) */
    }
}

void lce_photo_state(lce_photo *ph, lce_state *st)
{
    const size_t n = (size_t)ph->n_cs * (size_t)ph->n_z;
    LCE_STATE_D(st, "photo.nc0", ph->nc0, n);
    LCE_STATE_D(st, "photo.nc", ph->nc, n);
    LCE_STATE_D(st, "photo.J", ph->J, n);
    LCE_STATE_D(st, "photo.H", ph->H, n);
    LCE_STATE_D(st, "photo.H1", ph->H1, n);
    LCE_STATE_D(st, "photo.m0", ph->m0, n);
    LCE_STATE_D(st, "photo.m", ph->m, n);
    LCE_STATE_D(st, "photo.mtag0", ph->mtag0, n);
}

/* ---- the n_z error model (tests/nz_error.sh; docs/accuracy.md) -----------------------
 * Measured on bend (effects both and chemical; h = 10..200 um, h/d = 1.25..25; n_z = 4..24;
 * relative errors 1e-5..4e-2 of the probe's largest spontaneous curvature against n_z = 96):
 *   e = 9.1e-3 (h/d)^2.55 n_z^-4.38,
 * every measured point above 1e-5 within a factor 2.5 of it (below, the thermal part's
 * second order takes over: heat.c) -- the bleaching front, a logistic of width
 * d, is what the layers must resolve; Gregory's rule is exact up to quartics, so the error
 * falls fast once dz/d < 1.  n_z < 4 leaves the rule without its end corrections:
 * 1.4e-3 at n_z = 3 and 3.2e-3 at n_z = 2 already for h/d = 1.25. */
#define NZ_C 9.1e-3
#define NZ_ALPHA 2.55
#define NZ_BETA 4.38
#define NZ_TARGET 1e-4

double lce_photo_nz_error(const lce_params *p, int n_z)
{
    return NZ_C * pow(p->h / p->d, NZ_ALPHA) * pow((double)n_z, -NZ_BETA);
}

int lce_photo_nz_needed(const lce_params *p, double target)
{
    double n = pow(2.0 * NZ_C * pow(p->h / p->d, NZ_ALPHA) / target, 1.0 / NZ_BETA);
    return n <= 4.0 ? 4 : n >= 1e4 ? 10000 : (int)ceil(n);
}

void lce_photo_warnings(const lce_params *p, lce_warnings *w)
{
    if (p->effects == LCE_FX_THERMAL) return;   /* n_c does not enter eq. (1) */
    const int need = lce_photo_nz_needed(p, NZ_TARGET), nz = p->n_z;
    if (nz == 1)
        lce_warn_add(w, "n_z = 1: one layer has no through-thickness gradient, so no spontaneous "
                        "curvature at all; set n_z >= %d", need);
    else if (nz < 4)
        lce_warn_add(w, "n_z = %d is too few layers for the curvature moment's end corrections: "
                        "expect ~1e-3 or more relative error in the spontaneous curvature; set "
                        "n_z >= %d", nz, need);
    else if (nz < need)
        lce_warn_add(w, "n_z = %d is coarse for h/d = %.3g (layers of dz/d = %.2g for a bleaching "
                        "front of width ~d): expect ~%.0e relative error in the spontaneous "
                        "curvature; set n_z >= %d", nz, p->h / p->d, p->h / (p->d * nz),
                     lce_photo_nz_error(p, nz), need);
}

/* ---- the semi-discrete column (the stability analysis) ------------------------------ */

void lce_photo_column(const lce_params *p, int n_z, int face, double Jin, const double *nc,
                      double *rate, double *H, double *drate_dn, double *drate_dJ,
                      double *dH_dn, double *dH_dJ)
{
    const double c = p->h / n_z / p->d, G = p->Gamma, zeta = p->zeta;
    const double itau = p->decay ? 1.0 / p->tau : 0.0, umd = p->decay ? p->U_minus_Delta : 0.0;
    if (drate_dn) memset(drate_dn, 0, (size_t)n_z * (size_t)n_z * sizeof(double));
    if (dH_dn) memset(dH_dn, 0, (size_t)n_z * (size_t)n_z * sizeof(double));
    const int j0 = first_layer(face, n_z), dj = layer_step(face);
    double Jk = Jin, P = 1.0;   /* J entering layer k, and its share of Jin (prod of E) */
    for (int k = 0, j = j0; k < n_z; k++, j += dj) {
        const double a = c * (1.0 - nc[j]), em = -expm1(-a), E = 1.0 - em;   /* eq. (5) */
        const double Ja = Jk * em;
        if (rate) rate[j] = G / c * Ja - itau * nc[j];                         /* eq. (2) */
        if (H) H[j] = zeta / c * Ja + umd * itau * nc[j];                      /* eq. (4) */
        /* d Ja_j/d n_j = -c J_in E_j; d Ja_j/d n_m = c Ja_j (m before j: J_in grows) */
        for (int m = 0, l = j0; m <= k; m++, l += dj) {
            const double dJa = m < k ? c * Ja : -c * Jk * E;
            if (drate_dn) drate_dn[j + (size_t)n_z * l] = G / c * dJa - (m == k ? itau : 0.0);
            if (dH_dn) dH_dn[j + (size_t)n_z * l] = zeta / c * dJa + (m == k ? umd * itau : 0.0);
        }
        if (drate_dJ) drate_dJ[j] = G / c * P * em;
        if (dH_dJ) dH_dJ[j] = zeta / c * P * em;
        Jk *= E;
        P *= E;
    }
}

/* One layer's steady n: f(n) = beta (1 - e^{-c (1 - n)}) - n = 0, f decreasing and
 * concave, f(1) = -1 < 0: Newton from n = 1 descends monotonically to the root (the
 * tangent of a concave function lies above it); stop when it stops descending.  In n
 * (not 1 - n) so that a weakly lit layer's small n keeps its relative precision. */
static double steady_layer(double beta, double c)
{
    if (!(beta > 0.0)) return 0.0;
    double n = 1.0;
    for (int it = 0; it < 200; it++) {
        const double a = c * (1.0 - n);
        const double f = beta * -expm1(-a) - n, fp = -beta * c * exp(-a) - 1.0;
        const double nn = n - f / fp;
        if (!(nn < n)) break;     /* round-off reached: the iterates no longer descend */
        n = nn > 0.0 ? nn : 0.0;
    }
    return n;
}

int lce_photo_column_steady(const lce_params *p, int n_z, int face, double Jin, double *nc)
{
    if (!(Jin >= 0.0) || !isfinite(Jin)) return LCE_EARG;
    if (!p->decay && Jin > 0.0 && p->Gamma > 0.0) return LCE_EARG;
    const double c = p->h / n_z / p->d;
    const double bt = p->decay ? p->Gamma * p->tau / c : 0.0;
    const int j0 = first_layer(face, n_z), dj = layer_step(face);
    double Jk = Jin;
    for (int k = 0, j = j0; k < n_z; k++, j += dj) {
        nc[j] = steady_layer(bt * Jk, c);
        Jk *= exp(-c * (1.0 - nc[j]));
    }
    return LCE_OK;
}
