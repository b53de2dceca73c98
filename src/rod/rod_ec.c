/* rod_ec.c -- the energy-conserving Newmark step of the rod (inertia = on), eqs. (8)-(9)
 * in time with the element of rod.c.
 *
 * Newmark average acceleration (beta = 1/4, gamma = 1/2) kinematics,
 * q_{n+1} = q_n + dt/2 (v_n + v_{n+1}), with the momentum balance averaged over the step
 * and the internal forces taken as a discrete gradient (energy-momentum variant): plain
 * Newmark with the constraint forces at t_{n+1} was measured to lose 4e-3 of the energy
 * in 100 periods at small amplitude and to blow up (+22 % in 20 steps, then Newton
 * failure) on the 1 rad release.  The variant satisfies
 *   E_kin + E_el + E_grav at n+1 = same at n - dt c sum m |v_mid|^2   (fixed inputs)
 * exactly (to the Newton tolerance): node rows times (q_{n+1} - q_n) give the change of
 * kinetic energy; the bending energy is quadratic and gravity linear, so their midpoint
 * gradients are exact discrete gradients; the axial/shear part uses D(q_{n+1}) - D(q_n)
 * = DD . (q_{n+1} - q_n) for the strain measures D1 (axial), D2 (shear) with the axial
 * force at the mean, Nm = (N_n + N_{n+1})/2, and D2 = 0 at both ends of the step.
 * Translational mass: consistent linear-element mass (MASS_MIX = 1; measured frequency
 * error on the graded mesh 7.8e-4 lumped vs -5.8e-5 consistent), rotary inertia J_i
 * lumped.  The scheme needs q_0, v_0 = 0 and N_0 = EA (eps - eps_bar) of the initial
 * shape only (no initial acceleration); reported accelerations are the step means
 * (v_{n+1} - v_n)/dt and f at t_{n+1} is (N_{n+1} c + Q c_perp)/|c|^2.
 *
 * The step equations (rod_assemble_ec):
 *   (2/dt^2) m (q - q_n - dt v_n) + c m (q - q_n)/dt + m g e2 + dPi_b/dq(q_mid)
 *     + sum_e dS_e [Nm_e DD1_e + Q_e DD2_e] = 0,
 *   D1_e(q) - 1 - eps_bar_e - (2 Nm_e - N_n,e)/EA = 0,   D2_e(q) = 0,
 * with D1 + i D2 = (r_{e+1} - r_e) . (t, n)(tm) / (dS sinc(d)) (axial and shear strain
 * measures), DD the discrete gradients (D(q_{n+1}) - D(q_n) = DD . (q_{n+1} - q_n)
 * exactly), Nm the mean axial force and Q the shear multiplier.  The unknown slots of an
 * element hold the mean internal force fm = Nm u1 + Q u2 (global components), so the
 * translation rows stay -fm, +fm and the band stays kl = ku = 5.
 * Per element, in this order: the frame (ec_frame: w = h t, h n at n+1, their mean and
 * the force directions u1, u2), the forces and the mean chord (ec_forces), the discrete
 * gradient of w (ec_gradient), the residual rows (ec_rows) and their Jacobian
 * (ec_jacobian); the mass rows (ec_mass_rows) come first, the boundary rows last
 * (rod_finish_rows).  Stress-rate (damping) terms belong in ec_forces / ec_rows, terms at
 * the tip node after the element loop. */
#include <string.h>

#include "lce_error.h"
#include "rod_impl.h"

/* Start-of-step data of the step (scaled dt), constant over its Newton solve.  Per
 * element: mean angle m0, half turning d0, h0 = 1/sinc(d0), t(m0), lambda_n = D1(q_n),
 * and the constant kvc of the axial Kelvin-Voigt row (ec_forces).  Per dof: the inertia
 * and velocity offsets ca a_n and dkv of the time integrator (rod_impl.h, rod_ga). */
void rod_prep_step(rod_priv *P, double dt)
{
    const double *u0 = P->u_acc;
    const rod_ga *g = &P->ga;
    for (int j = 0; j < 3 * (P->n + 1); j++) {
        P->offa[j] = g->ca * P->an_acc[j];
        P->dkv[j] = dt * (g->kvv * P->v_acc[j] + dt * g->kva * P->an_acc[j]);
    }
    /* axial strain rate at n+1-af: (cv (D1 - lambda_n) + dke)/dt; the row of ec_forces is
     * D1 kvs - [1 + eps_bar + (cN F - cN0 N_n)/EA + kvc] with F = N_af + EA zeta rate */
    const double z1 = P->zeta * g->cN * g->cv / dt, z2 = P->zeta * g->cN / dt;
    P->kvs = 1.0 + z1;
    P->kvi = 1.0 / P->kvs;
    P->kbc = g->cf + P->zeta * g->cv / dt;   /* bending stiffness of the moment rows */
    for (int e = 0; e < P->n; e++) {
        double *p0 = P->pre + PRE * e, hp, hpp;
        p0[0] = 0.5 * (u0[5 * e + 2] + u0[5 * e + 7]);
        p0[1] = 0.5 * (u0[5 * e + 7] - u0[5 * e + 2]);
        rod_hinv(p0[1], &p0[2], &hp, &hpp);
        p0[3] = cos(p0[0]);
        p0[4] = sin(p0[0]);
        p0[5] = 1.0 + P->eb_acc[e] + P->N_acc[e] / P->a;
        const double dke = dt * (g->kvv * P->ed_acc[e] + dt * g->kva * P->edd_acc[e]);
        p0[6] = z1 * p0[5] - z2 * dke;
        p0[7] = hp / p0[2];   /* h'/h at q_n (ec_geometry) */
    }
}

/* Inertia, damping and gravity rows: lumped m_i (J_i for the rotations) on the diagonal,
 * then the translational mass moved to the consistent one.  Inertia M a_{n+1-am} and the
 * viscous force c M v_{n+1-af} of the time integrator (at rho = 1: M (v_{n+1} - v_n)/dt
 * and c M (q - q_n)/dt). */
static void ec_mass_rows(const rod_priv *P, const double *u, double dt, double *R, lce_band *J)
{
    const rod_ga *g = &P->ga;
    const double c2 = g->cM / (dt * dt), cv = g->cv, *u0 = P->u_acc;
    for (int i = 0; i <= P->n; i++)
        for (int d = 0; d < 3; d++) {
            int row = 5 * i + d, j = 3 * i + d;
            double mass = d < 2 ? P->m[i] : P->Jr[i], cd = d < 2 ? P->c : 0.0;
            double dq = u[row] - u0[row];
            R[row] += mass * (c2 * (dq - dt * P->v_acc[j]) + P->offa[j] +
                              cd * (cv * dq + P->dkv[j]) / dt);
            if (d == 1) R[row] += mass * (P->g * P->lf);
            if (J) lce_band_add(J, row, row, mass * (c2 + cd * cv / dt));
        }
    /* translational mass: lumped m_i minus the coupling moved off-diagonal, MASS_MIX
     * times the consistent linear-element mass dS/6 [[2, 1], [1, 2]] (constant, SPD) */
    for (int e = 0; e < P->n; e++) {
        const double mo = rod_mass_off(P, e);
        for (int d = 0; d < 2; d++) {
            const int a = 5 * e + d, b = a + 5, ja = 3 * e + d, jb = ja + 3;
            const double qa = u[a] - u0[a], qb = u[b] - u0[b];
            double za = c2 * (qa - dt * P->v_acc[ja]) + P->offa[ja] + P->c * (cv * qa + P->dkv[ja]) / dt;
            double zb = c2 * (qb - dt * P->v_acc[jb]) + P->offa[jb] + P->c * (cv * qb + P->dkv[jb]) / dt;
            R[a] += mo * (zb - za);
            R[b] += mo * (za - zb);
            if (J) {
                double k = mo * (c2 + P->c * cv / dt);
                lce_band_add(J, a, b, k);
                lce_band_add(J, b, a, k);
                lce_band_add(J, a, a, -k);
                lce_band_add(J, b, b, -k);
            }
        }
    }
}

/* One element of the step: what each phase computes for the next. */
typedef struct {
    /* ec_frame: start-of-step data (rod_prep_step) and the new element angles */
    const double *p0;
    double m0, d0, h0, t0[2], m1, d1;
    double h1, h1p, s2, t1[2], n1[2];   /* s2 = sinc''(d1) (ec_geometry) */
    chord k1;                             /* c, ca, cb at n+1 (caa.. unused) */
    double c0[2];                         /* chord at n */
    double w1[2], w2[2], w1k[2][2], w2k[2][2];  /* h t, h n at n+1; theta-derivatives */
    double wb[2], W2, u1[2], u2[2], u1k[2][2], u2k[2][2];
    /* ec_forces */
    double Nm, Q, Nmk[2], Qk[2], lam1, iaF;
    double db[2], dbk[2][2], dbN[2];
    /* ec_gradient */
    double Wh[2][2][2], dWh[2][2][2][2];
} ec_elem;

/* Frame of element e at u: w1 = h t, w2 = h n at n+1 (h = 1/sinc(d1)) and, with jac,
 * their theta-derivatives (k = a, b); the mean wb of h t over the step, u1 = wb/|wb|^2,
 * u2 = R90 u1 (and derivatives with jac).  Quantities only the Jacobian needs are skipped
 * in the residual-only calls of modified Newton (jac = 0). */
ROD_INLINE void ec_frame(const rod_priv *P, const double *u, int e, int jac, ec_elem *x)
{
    const int ta = 5 * e + 2, tb = ta + 5;
    const double *p0 = x->p0 = P->pre + PRE * e;
    x->m0 = p0[0];
    x->d0 = p0[1];
    x->h0 = p0[2];
    x->t0[0] = p0[3];
    x->t0[1] = p0[4];
    x->m1 = 0.5 * (u[ta] + u[tb]);
    x->d1 = 0.5 * (u[tb] - u[ta]);
    double s, sp, spp;
    rod_sinc3(x->d1, &s, &sp, &spp);
    const double h1 = x->h1 = 1.0 / s, h1p = x->h1p = -sp / (s * s);
    x->s2 = spp;
    double *t1 = x->t1, *n1 = x->n1;
    t1[0] = cos(x->m1);
    t1[1] = sin(x->m1);
    n1[0] = -t1[1];
    n1[1] = t1[0];
    for (int j = 0; j < 2; j++) {   /* c = sinc(d1) t(m1) and its theta-derivatives */
        x->k1.c[j] = s * t1[j];
        x->k1.ca[j] = 0.5 * (s * n1[j] - sp * t1[j]);
        x->k1.cb[j] = 0.5 * (s * n1[j] + sp * t1[j]);
    }
    x->c0[0] = x->t0[0] / x->h0;
    x->c0[1] = x->t0[1] / x->h0;
    for (int j = 0; j < 2; j++) {
        x->w1[j] = h1 * t1[j];
        x->w1k[0][j] = 0.5 * (h1 * n1[j] - h1p * t1[j]);
        x->w1k[1][j] = 0.5 * (h1 * n1[j] + h1p * t1[j]);
    }
    rot90(x->w1, x->w2);
    rot90(x->w1k[0], x->w2k[0]);
    rot90(x->w1k[1], x->w2k[1]);
    /* w at n+1-af, wb = (1 - af) w1 + af w0 (rho_inf = 1: the step mean, the r-part of
     * the discrete gradient; else also the r-part of the geometry at n+1-af, see
     * ec_geometry); u1 = wb/|wb|^2, u2 = R90 u1; Nm = f.u1, Q = f.u2 (ec_forces) */
    const double cf = P->ga.cf, rf = P->ga.rf;
    x->wb[0] = cf * (x->w1[0] + rf * (x->h0 * x->t0[0]));
    x->wb[1] = cf * (x->w1[1] + rf * (x->h0 * x->t0[1]));
    const double W2 = x->W2 = dot2(x->wb, x->wb);
    x->u1[0] = x->wb[0] / W2;
    x->u1[1] = x->wb[1] / W2;
    rot90(x->u1, x->u2);
    memset(x->u1k, 0, sizeof x->u1k);
    memset(x->u2k, 0, sizeof x->u2k);
    for (int k = 0; jac && k < 2; k++) {
        double pw = cf * dot2(x->wb, x->w1k[k]);
        for (int j = 0; j < 2; j++)
            x->u1k[k][j] = cf * x->w1k[k][j] / W2 - 2.0 * x->wb[j] * pw / (W2 * W2);
        rot90(x->u1k[k], x->u2k[k]);
    }
}

/* Mean axial force Nm, shear multiplier Q (and their theta-derivatives), the stretch at
 * n+1 and dbar, the mean of r_{e+1} - r_e on the constraint manifold. */
static inline void ec_forces(const rod_priv *P, const double *u, int e, const double *eb, ec_elem *x)
{
    const double ia = 1.0 / P->a, ds = P->ds[e];
    const double *f = u + 5 * e + 3;
    x->Nm = dot2(f, x->u1);   /* F: the force multiplying DD1 (elastic at n+1-af + viscous) */
    x->Q = dot2(f, x->u2);
    x->Nmk[0] = dot2(f, x->u1k[0]);
    x->Nmk[1] = dot2(f, x->u1k[1]);
    x->Qk[0] = dot2(f, x->u2k[0]);
    x->Qk[1] = dot2(f, x->u2k[1]);
    const double Nn = P->N_acc[e], lam0 = x->p0[5], cN = P->ga.cN, cN0 = P->ga.cN0;
    /* lambda_{n+1} from F = (1 - af) N_{n+1} + af N_n + EA zeta (strain rate at n+1-af) */
    x->lam1 = (1.0 + eb[e] + (cN * x->Nm - cN0 * Nn) * ia + x->p0[6]) * P->kvi;
    const double iaF = x->iaF = cN * ia * P->kvi;   /* d lambda_{n+1} / dF */
    for (int j = 0; j < 2; j++) {
        x->db[j] = 0.5 * ds * (lam0 * x->c0[j] + x->lam1 * x->k1.c[j]);
        x->dbN[j] = 0.5 * ds * x->k1.c[j] * iaF;   /* d dbar / d Nm */
        x->dbk[0][j] = 0.5 * ds * x->lam1 * x->k1.ca[j] + x->dbN[j] * x->Nmk[0];
        x->dbk[1][j] = 0.5 * ds * x->lam1 * x->k1.cb[j] + x->dbN[j] * x->Nmk[1];
    }
}

/* Discrete gradient of w over the step: What_jk = (-/+ P_j + Q_j)/2 and, with jac,
 * d What_jk / d theta_l. */
static inline void ec_gradient(int jac, ec_elem *x)
{
    const double *t0 = x->t0, *t1 = x->t1, *n1 = x->n1, h0 = x->h0, h1 = x->h1, h1p = x->h1p;
    double H, H1 = 0.0;
    rod_hdiv(x->d0, x->d1, &H, jac ? &H1 : NULL);
    const double phi = 0.5 * (x->m1 - x->m0);
    double sg, sg1, sg2;
    rod_sinc3(phi, &sg, &sg1, &sg2);
    /* t((m0 + m1)/2) = (t0 + t1)/|t0 + t1| while |m1 - m0| < 2 pi/3 */
    double tm[2] = {t0[0] + t1[0], t0[1] + t1[1]}, tq = dot2(tm, tm);
    if (tq > 1.0) {
        tq = 1.0 / sqrt(tq);
        tm[0] *= tq;
        tm[1] *= tq;
    } else {
        const double mm = 0.5 * (x->m0 + x->m1);
        tm[0] = cos(mm);
        tm[1] = sin(mm);
    }
    double nm[2];
    rot90(tm, nm);
    const double hb = 0.5 * (h0 + h1);
    double tb_[2] = {0.5 * (t0[0] + t1[0]), 0.5 * (t0[1] + t1[1])}, nb[2];
    rot90(tb_, nb);
    double Pj[2][2], Qj[2][2], dPm[2][2], dPd[2][2], dQm[2][2], dQd[2][2];
    for (int j = 0; j < 2; j++) {
        Pj[0][j] = H * tb_[j];
        Qj[0][j] = hb * sg * nm[j];
        Pj[1][j] = H * nb[j];
        Qj[1][j] = -hb * sg * tm[j];
    }
    for (int j = 0; jac && j < 2; j++) {
        dPm[0][j] = 0.5 * H * n1[j];
        dPd[0][j] = H1 * tb_[j];
        dQm[0][j] = 0.5 * hb * (sg1 * nm[j] - sg * tm[j]);
        dQd[0][j] = 0.5 * h1p * sg * nm[j];
        dPm[1][j] = -0.5 * H * t1[j];
        dPd[1][j] = H1 * nb[j];
        dQm[1][j] = -0.5 * hb * (sg1 * tm[j] + sg * nm[j]);
        dQd[1][j] = -0.5 * h1p * sg * tm[j];
    }
    /* What[j][k], and d What[j][k] / d theta_l */
    for (int j = 0; j < 2; j++)
        for (int k = 0; k < 2; k++) {
            double sk = k ? 1.0 : -1.0;
            for (int c = 0; c < 2; c++) {
                x->Wh[j][k][c] = 0.5 * (sk * Pj[j][c] + Qj[j][c]);
                for (int l = 0; jac && l < 2; l++) {
                    double sl = l ? 1.0 : -1.0;
                    double dP = 0.5 * dPm[j][c] + 0.5 * sl * dPd[j][c];
                    double dQ = 0.5 * dQm[j][c] + 0.5 * sl * dQd[j][c];
                    x->dWh[j][k][l][c] = 0.5 * (sk * dP + dQ);
                }
            }
        }
}

/* Bending moment (11) of element e at n+1-af with its Kelvin-Voigt part (scaled):
 * cf (kappa_{n+1} + rf kappa_n) - cf (kappa_s,{n+1} + rf kappa_s,n), at rho = 1 the
 * midpoint, whose gradient of the quadratic Pi_b is exact (kappa_s at the step midpoint
 * too: second order when the light changes it); plus zeta times the curvature rate at
 * n+1-af, (cv (dtheta_b - dtheta_a) + dkv_b - dkv_a)/(dt dS). */
ROD_INLINE double ec_moment(const rod_priv *P, const double *u, int e, const double *ks, double dt)
{
    const int ta = 5 * e + 2, tb = ta + 5, ja = 3 * e + 2, jb = ja + 3;
    const double ds = P->ds[e], *u0 = P->u_acc, cf = P->ga.cf, rf = P->ga.rf;
    const double Mt = cf * (u[tb] - u[ta] + rf * u0[tb] - rf * u0[ta]) / ds - cf * (ks[e] + rf * P->ks_acc[e]) * P->L;
    const double rate = P->ga.cv * (u[tb] - u0[tb] - (u[ta] - u0[ta])) + P->dkv[jb] - P->dkv[ja];
    return P->zeta != 0.0 ? Mt + P->zeta * rate / (dt * ds) : Mt;
}

/* Generalized-alpha only (cg = 1/2 - af != 0): the force magnitudes F, Q multiply the
 * geometry at n+1-af, DD + cg (grad D(q_{n+1}) - grad D(q_n)), which differs from the
 * discrete gradient DD (the midpoint's) by O(dt): without it the step is first order
 * where the rod turns (measured on oscill at rho_inf = 0.8: energy created in proportion
 * to dt, W_num -1.8e-9, -7.9e-10, -3.7e-10 J at 2 s for dt = 5e-4, 2.5e-4, 1.25e-4) --
 * the inertia's generalized-alpha weights need the geometric stiffness F grad^2 D1 +
 * Q grad^2 D2 at n+1-af like the material part.  The r-part of the correction is in the
 * frame (wb = (1 - af) w1 + af w0, ec_frame: the translation rows stay -f, +f); the
 * theta-part, with dr on the constraint manifold (lambda dS c, as dbar: the band stays
 * kl = ku = 5), is cg dS [F s_k (lambda1 g1 - lambda0 g0)/2 - Q (lambda1 - lambda0)/2],
 * g = h'/h, s_a = -1, s_b = +1. */
static void ec_geometry(const rod_priv *P, int e, const ec_elem *x, double *R, lce_band *J)
{
    const int ta = 5 * e + 2, fr = ta + 1, th[2] = {ta, ta + 5};
    const double cg = P->ga.cg * 0.5 * P->ds[e], F = x->Nm, Q = x->Q;
    const double lam0 = x->p0[5], g0 = x->p0[7], lam1 = x->lam1, g1 = x->h1p / x->h1;
    const double A = lam1 * g1 - lam0 * g0, B = lam1 - lam0;
    for (int k = 0; k < 2; k++) R[th[k]] += cg * (F * (k ? A : -A) - Q * B);
    if (!J) return;
    /* lambda1 depends on F (iaF) and so on theta_l (F_l = Nmk[l]) and f (u1); g1 on d1 */
    const double h = x->h1, hp = x->h1p, hpp = -x->s2 * h * h + 2.0 * hp * hp / h;
    const double gp = (hpp * h - hp * hp) / (h * h), iaF = x->iaF;
    for (int k = 0; k < 2; k++) {
        const double sk = k ? 1.0 : -1.0;
        for (int l = 0; l < 2; l++) {
            const double sl = l ? 0.5 : -0.5;   /* d d1 / d theta_l */
            const double dA = iaF * x->Nmk[l] * g1 + lam1 * gp * sl, dB = iaF * x->Nmk[l];
            lce_band_add(J, th[k], th[l], cg * (sk * (x->Nmk[l] * A + F * dA) - x->Qk[l] * B - Q * dB));
        }
        for (int d = 0; d < 2; d++) {
            const double dl = iaF * x->u1[d];   /* d lambda1 / d f_d */
            lce_band_add(J, th[k], fr + d, cg * (sk * (x->u1[d] * A + F * g1 * dl) - x->u2[d] * B - Q * dl));
        }
    }
}

/* Residual rows of element e: translation -fm, +fm (8), rotation (9) with the moment of
 * ec_moment and the discrete gradient, the constraint rows D1, D2 (6), (10); the force
 * and moment magnitudes for the residual norm. */
static inline void ec_rows(const rod_priv *P, const double *u, int e, const double *eb,
                    const double *ks, double dt, const ec_elem *x, double *R, double *fmax,
                    double *mmax)
{
    const int ra = 5 * e, rb = ra + 5, ta = ra + 2, tb = rb + 2, fr = ra + 3;
    const double ia = 1.0 / P->a, ds = P->ds[e];
    const double f[2] = {u[fr], u[fr + 1]};
    const double Mt = ec_moment(P, u, e, ks, dt);
    if (fabs(f[0]) > *fmax) *fmax = fabs(f[0]);
    if (fabs(f[1]) > *fmax) *fmax = fabs(f[1]);
    if (fabs(Mt) + fabs(u[tb] - u[ta]) / ds > *mmax) *mmax = fabs(Mt) + fabs(u[tb] - u[ta]) / ds;
    for (int d = 0; d < 2; d++) {
        R[ra + d] -= f[d];
        R[rb + d] += f[d];
    }
    double G[2];
    for (int k = 0; k < 2; k++) {
        double a1 = dot2(x->db, x->Wh[0][k]), a2 = dot2(x->db, x->Wh[1][k]);
        G[k] = x->Nm * a1 + x->Q * a2;
    }
    R[ta] += -Mt + G[0];
    R[tb] += Mt + G[1];
    const double dr[2] = {u[rb] - u[ra], u[rb + 1] - u[ra + 1]};
    R[fr] = dot2(dr, x->w1) / ds * P->kvs - 1.0 - eb[e] -
            (P->ga.cN * x->Nm - P->ga.cN0 * P->N_acc[e]) * ia - x->p0[6];
    R[fr + 1] = dot2(dr, x->w2) / ds;
}

/* Jacobian of the rows of ec_rows. */
static void ec_jacobian(const rod_priv *P, const double *u, int e, const ec_elem *x, lce_band *J)
{
    const int ra = 5 * e, rb = ra + 5, ta = ra + 2, tb = rb + 2, fr = ra + 3;
    const double ia = 1.0 / P->a, ds = P->ds[e], iaR = P->ga.cN * ia, kvs = P->kvs;
    const double dr[2] = {u[rb] - u[ra], u[rb + 1] - u[ra + 1]};
    for (int d = 0; d < 2; d++) {
        lce_band_add(J, ra + d, fr + d, -1.0);
        lce_band_add(J, rb + d, fr + d, 1.0);
        lce_band_add(J, fr, ra + d, -x->w1[d] / ds * kvs);
        lce_band_add(J, fr, rb + d, x->w1[d] / ds * kvs);
        lce_band_add(J, fr + 1, ra + d, -x->w2[d] / ds);
        lce_band_add(J, fr + 1, rb + d, x->w2[d] / ds);
        lce_band_add(J, fr, fr + d, -iaR * x->u1[d]);
    }
    const double kb = P->kbc / ds;
    lce_band_add(J, ta, ta, kb);
    lce_band_add(J, tb, tb, kb);
    lce_band_add(J, ta, tb, -kb);
    lce_band_add(J, tb, ta, -kb);
    const int th[2] = {ta, tb};
    for (int k = 0; k < 2; k++) {
        double a1 = dot2(x->db, x->Wh[0][k]), a2 = dot2(x->db, x->Wh[1][k]);
        for (int l = 0; l < 2; l++) {
            double v = x->Nmk[l] * a1 + x->Qk[l] * a2
                       + x->Nm * (dot2(x->dbk[l], x->Wh[0][k]) + dot2(x->db, x->dWh[0][k][l]))
                       + x->Q * (dot2(x->dbk[l], x->Wh[1][k]) + dot2(x->db, x->dWh[1][k][l]));
            lce_band_add(J, th[k], th[l], v);
        }
        double cw = x->Nm * dot2(x->dbN, x->Wh[0][k]) + x->Q * dot2(x->dbN, x->Wh[1][k]);
        for (int d = 0; d < 2; d++)
            lce_band_add(J, th[k], fr + d, x->u1[d] * (a1 + cw) + x->u2[d] * a2);
        lce_band_add(J, fr, th[k], dot2(dr, x->w1k[k]) / ds * kvs - iaR * x->Nmk[k]);
        lce_band_add(J, fr + 1, th[k], dot2(dr, x->w2k[k]) / ds);
    }
}

/* Residual R (and Jacobian J if not NULL) of one step from the accepted state to u
 * (scaled dt), rows as in the file header.  The scaled RMS residual in *rn; LCE_OK or
 * LCE_ENAN.  Needs rod_prep_step for the accepted state. */
int rod_assemble_ec(rod_priv *P, const double *u, double dt, const double *eb,
                    const double *ks, double *R, lce_band *J, double *rn)
{
    double fmax = 0.0, mmax = 0.0;
    const int jac = J != NULL;
    if (J) lce_band_zero(J);
    memset(R, 0, (size_t)P->N * sizeof *R);
    ec_mass_rows(P, u, dt, R, J);
    for (int e = 0; e < P->n; e++) {
        ec_elem x;
        ec_frame(P, u, e, jac, &x);
        ec_forces(P, u, e, eb, &x);
        ec_gradient(jac, &x);
        ec_rows(P, u, e, eb, ks, dt, &x, R, &fmax, &mmax);
        if (J) ec_jacobian(P, u, e, &x, J);
        if (P->ga.cg != 0.0) ec_geometry(P, e, &x, R, J);
    }
    rod_tip_rows(P, R);
    return rod_finish_rows(P, u, R, J, fmax, mmax, rn);
}

/* Velocities, accelerations, strain rates and the step's dissipation (rod_kinematics),
 * elastic axial force and shear multiplier at n+1 from the converged step. */
void rod_finish_dynamic(rod_priv *P, double dt, const double *eb)
{
    double *lam = P->du;   /* D1(q_{n+1}) per element (Newton's scratch is free now) */
    for (int e = 0; e < P->n; e++) lam[e] = rod_axial_strain(P, P->u, e) + 1.0;
    rod_kinematics(P, dt, lam);
    for (int e = 0; e < P->n; e++) {
        P->N_cur[e] = P->a * (lam[e] - 1.0 - eb[e]);
        /* shear multiplier Q = fm . u2 with u2 from the mean frame of the step */
        ec_elem x;
        ec_frame(P, P->u, e, 0, &x);
        const double *f = P->u + 5 * e + 3;
        P->Q_cur[e] = (-f[0] * x.wb[1] + f[1] * x.wb[0]) / x.W2;
    }
}

/* The dynamic step (energy-conserving Newmark or generalized-alpha: the coefficients of
 * P->ga); a failure is retried once from the start-of-step positions with a fresh
 * Jacobian. */
static int solve_newmark(lce_rod *r, rod_priv *P, double dts, const double *eb, const double *ks,
                         int *iters)
{
    int rc = rod_newton(r, P, 1, dts, eb, ks, iters);
    if (rc != LCE_OK) {
        memcpy(P->u, P->u_acc, (size_t)P->N * sizeof *P->u);
        P->lu_ok = 0;
        rc = rod_newton(r, P, 1, dts, eb, ks, iters);
    }
    return rc;
}

/* rho_inf = 1 whatever the scene says, and the scene's rho_inf < 1 (rod_ga.c) */
const rod_method rod_method_newmark = {"newmark-energy-conserving", solve_newmark,
                                       rod_theta_linear, rod_shape_linear, 2, 1, 1, 0, 0, 1.0};
const rod_method rod_method_galpha = {"generalized-alpha", solve_newmark, rod_theta_linear,
                                      rod_shape_linear, 2, 1, 1, 0, 0, -1.0};
