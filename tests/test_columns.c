/* test_columns.c -- every output column against its definition on a state whose answer is
 * known in closed form (README "Output"; issue 11 item 6): history.tsv, shapes.tsv and
 * profiles.tsv written by the real run loop, then read back.
 *
 * The states: in the dark (J = 0, nothing changes n_c) with T frozen (k_a = 1e-16, h_c = 0:
 * thickness diffusion time 2e12 s, heat_model = cn), the cross-section at S holds linear
 * profiles in z whose coefficients are linear in S (so that a volume mean, a probe value,
 * the last cross-section and a neighbour differ):
 *   n_c = a(S) + b(S) z,   T = T_0 + c(S) + d z   (layer values at the layer centres),
 * hence eps_p = -(C_ch a + C_th c) - (C_ch b + C_th d) z (eq. 1) and
 *   eps_bar(S) = -(C_ch a + C_th c),  kappa_s(S) = (A/I) <-z eps_p> = C_ch b + C_th d  (10, 11).
 * Clamped-free: the spontaneous state, theta' = kappa_s, r' = (1 + eps_bar) t(theta), no
 * force, no energy (the shape by fine quadrature); clamped-clamped (uniform profiles):
 * straight, N = -EA eps_bar, M = -EI kappa_s, E_el = (EA eps_bar^2 + EI kappa_s^2) L/2; a
 * released arc under gravity (inertia on): E_kin against 1/2 int rho A |v|^2 dS + 1/2 sum
 * rho I l_i omega_i^2, E_tot conserved at E_el + E_grav of the exact arc. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "split.h"
#include "util_check.h"
#include "util_scene.h"

static table_t TH, TS, TP;

/* the profiles' coefficients at s = S/L (a, c: means; b, d: slopes [1/m], [K/m]) */
typedef struct { double a0, a1, b0, b1, c0, c1, d; } profile_t;
static double pa(const profile_t *q, double s) { return q->a0 + q->a1 * (s - 0.5); }
static double pb(const profile_t *q, double s) { return q->b0 * (1.0 + q->b1 * (s - 0.5)); }
static double pc(const profile_t *q, double s) { return q->c0 * (1.0 + q->c1 * (s - 0.5)); }

/* The profiles into every cross-section (probe included). */
static void prescribe(lce_split *s, const profile_t *q)
{
    const lce_params *p = s->p;
    const int nz = s->n_z;
    const double dz = p->h / nz;
    for (int i = 0; i < s->n_all; i++) {
        const double x = s->S_cs[i] / p->L;
        for (int j = 0; j < nz; j++) {
            double z = -0.5 * p->h + (j + 0.5) * dz;
            s->ph->nc0[i * nz + j] = pa(q, x) + pb(q, x) * z;
            if (s->ht) s->ht->T_n[i * nz + j] = s->ht->T[i * nz + j] = p->T_0 + pc(q, x) + q->d * z;
        }
    }
}

/* The spontaneous shape of the clamped-free beam at S: theta = int kappa_s, r = int (1 +
 * eps_bar) t(theta), by 5-point Gauss on 400 panels (theta exactly: kappa_s is linear). */
static void spont_shape(const lce_params *p, const profile_t *q, double S, double *x, double *y,
                        double *th)
{
    static const double G[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                0.5384693101056831, 0.9061798459386640};
    static const double W[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                0.4786286704993665, 0.2369268850561891};
    const double k0 = p->C_ch * pb(q, 0.0) + p->C_th * q->d, k1 = p->C_ch * q->b0 * q->b1 / p->L;
    double X = 0.0, Y = 0.0, hp = S / 400;
    for (int k = 0; k < 400; k++)
        for (int g = 0; g < 5; g++) {
            double u = (k + 0.5 + 0.5 * G[g]) * hp, s = u / p->L;
            double eb = -(p->C_ch * pa(q, s) + p->C_th * pc(q, s)), t = k0 * u + 0.5 * k1 * u * u;
            X += 0.5 * hp * W[g] * (1.0 + eb) * cos(t);
            Y += 0.5 * hp * W[g] * (1.0 + eb) * sin(t);
        }
    *x = X;
    *y = Y;
    *th = k0 * S + 0.5 * k1 * S * S;
}

/* One step of dt_out in the dark with frozen T: the rows at t = 0 and t = dt_out. */
static lce_split *frozen_run(const char *scene, const profile_t *q, const char *const *extra)
{
    static lce_params pp;                   /* lives with the split: one at a time */
    lce_params *p = &pp;
    load(p, scene);
    const char *const sets[] = {"J=0", "decay=off", "heat_model=cn", "k_a=1e-16", "h_c=0", "adapt=off",
                                "dt=0.05", "dt_out=0.05", "t_end=0.05", "dt_shape=0.05",
                                "probe_S=0.3", "n_z=6", NULL};
    for (int i = 0; sets[i]; i++) set(p, sets[i]);
    for (int i = 0; extra && extra[i]; i++) set(p, extra[i]);
    lce_split *s = lce_split_alloc(p, NULL);
    ck_assert_ptr_nonnull(s);
    prescribe(s, q);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    read_table(tmpdir, "history", &TH);
    read_table(tmpdir, "shapes", &TS);
    read_table(tmpdir, "profiles", &TP);
    rm_tmp();
    return s;
}

static void done(lce_split *s) { lce_split_free(s); }

#define H(name) TH.v[TH.n - 1][table_col(&TH, name)]

START_TEST(history_columns_clamped_free_spontaneous_arc)
{
    lce_params q0;
    load(&q0, "bend");
    /* kappa_s L = 1 from n_c (+-12.5 % along S), 0.2 from T; n_c mean 0.5 +- 0.1, T - T_0
     * 2 K +- 0.5 K along S */
    const profile_t q = {0.5, 0.2, 1.0 / (q0.L * q0.C_ch), 0.25, 2.0, 0.5, 0.2 / (q0.L * q0.C_th)};
    lce_split *s = frozen_run("bend", &q, NULL);
    const lce_params *p = s->p;
    const double h = p->h, dz = h / s->n_z, L = p->L, ps = p->probe_S;
    const double ztop = 0.5 * h - 0.5 * dz;
    double tip[3];
    spont_shape(p, &q, L, &tip[0], &tip[1], &tip[2]);
    ck_assert_int_eq(TH.n, 2);
    struct { const char *name; double want, tol; } c[] = {
        {"t", 0.05, 1e-15},
        /* the order-4 closed form on 6 elements: 3-point Gauss, measured 2.5e-11 L */
        {"tip_x", tip[0], 2e-10 * L},
        {"tip_y", tip[1], 2e-10 * L},
        {"stress", 0.0, 1e-9},                          /* f = 0: no force anywhere [Pa] */
        {"nc_avg", q.a0, 1e-14},                        /* volume mean: a linear in S, z */
        /* the beam's maximum: T at S = L (extrapolated, exact for T linear in S), top layer */
        {"T_max", p->T_0 + pc(&q, 1.0) + q.d * ztop, 1e-11},
        {"E_kin", 0.0, 0.0},
        {"E_el", 0.0, 1e-20},                           /* the spontaneous state */
        {"E_tot", 0.0, 1e-20},
        {"tip_theta", tip[2], 1e-12},
        {"nc_probe", pa(&q, ps), 1e-14},
        {"T_probe", p->T_0 + pc(&q, ps), 1e-11},
        /* eps_p of the top layer minus the bottom layer, (h - dz) apart */
        {"deps_probe", -(p->C_ch * pb(&q, ps) + p->C_th * q.d) * (h - dz), 1e-15},
        {"kappa_s_probe", p->C_ch * pb(&q, ps) + p->C_th * q.d, 1e-10},
        {"dt", 0.05, 1e-15},
    };
    for (size_t k = 0; k < sizeof c / sizeof *c; k++) {
        double v = H(c[k].name);
        fprintf(stderr, "clamped-free: %-13s %.15g (want %.15g, |diff| %.2e)\n", c[k].name, v,
                c[k].want, fabs(v - c[k].want));
        ck_assert_msg(fabs(v - c[k].want) <= c[k].tol, "%s = %.17g, want %.17g", c[k].name, v, c[k].want);
    }
    lce_split_stats st;
    lce_split_get_stats(s, &st);
    ck_assert_double_eq(H("split_iters"), (double)st.split_iters);   /* one step: its count */
    ck_assert_double_ge(H("split_iters"), 1.0);
    /* shapes.tsv: every point of the last snapshot on the spontaneous shape; profiles.tsv
     * at the probe: the layer centres and the prescribed values */
    int cs = table_col(&TS, "S"), cx = table_col(&TS, "x"), cy = table_col(&TS, "y");
    int ct = table_col(&TS, "theta"), rows = 0;
    double worst = 0.0;
    for (int i = 0; i < TS.n; i++) {
        if (TS.v[i][0] != 0.05) continue;
        double e[3];
        spont_shape(p, &q, TS.v[i][cs], &e[0], &e[1], &e[2]);
        worst = fmax(worst, hypot(TS.v[i][cx] - e[0], TS.v[i][cy] - e[1]) / L);
        worst = fmax(worst, fabs(TS.v[i][ct] - e[2]));
        rows++;
    }
    fprintf(stderr, "clamped-free: shapes.tsv %d points at t = 0.05, worst %.2e\n", rows, worst);
    ck_assert_int_ge(rows, 41);
    ck_assert_double_le(worst, 2e-10);
    int cz = table_col(&TP, "z"), cn = table_col(&TP, "nc"), cT = table_col(&TP, "T");
    ck_assert_int_eq(TP.n, 2 * s->n_z);
    for (int j = 0; j < s->n_z; j++) {
        const double *r = TP.v[s->n_z + j], z = -0.5 * h + (j + 0.5) * dz;
        ck_assert_double_eq(r[0], 0.05);
        ck_assert_double_eq_tol(r[cz], z, 1e-18);
        ck_assert_double_eq_tol(r[cn], pa(&q, ps) + pb(&q, ps) * z, 1e-14);
        ck_assert_double_eq_tol(r[cT], p->T_0 + pc(&q, ps) + q.d * z, 1e-11);
    }
    done(s);
}
END_TEST

START_TEST(history_columns_clamped_clamped_stress_and_energy)
{
    lce_params q0;
    load(&q0, "photostress");
    /* uniform along S (straight is then the exact equilibrium) */
    const profile_t q = {0.5, 0.0, 0.5 / (q0.L * q0.C_ch), 0.0, 2.0, 0.0, 0.1 / (q0.L * q0.C_th)};
    lce_split *s = frozen_run("photostress", &q, NULL);
    const lce_params *p = s->p;
    const double A = lce_area(p), I = lce_inertia(p), L = p->L;
    const double kap = p->C_ch * q.b0 + p->C_th * q.d, eb = -(p->C_ch * q.a0 + p->C_th * q.c0);
    const double sig = -p->E * eb;                /* tension: the beam wants to contract */
    const double Eel = 0.5 * (p->E * A * eb * eb + p->E * I * kap * kap) * L;
    struct { const char *name; double want, tol; } c[] = {
        {"tip_x", L, 1e-13 * L},
        {"tip_y", 0.0, 1e-13 * L},
        {"tip_theta", 0.0, 1e-12},
        {"stress", sig, 1e-13 * sig},
        {"E_kin", 0.0, 0.0},
        {"E_el", Eel, 1e-13 * Eel},
        {"E_tot", Eel, 1e-13 * Eel},
        {"kappa_s_probe", kap, 1e-12 * kap},
        {"nc_avg", q.a0, 1e-14},
    };
    for (size_t k = 0; k < sizeof c / sizeof *c; k++) {
        double v = H(c[k].name);
        fprintf(stderr, "clamped-clamped: %-13s %.15g (want %.15g, |diff| %.2e)\n", c[k].name, v,
                c[k].want, fabs(v - c[k].want));
        ck_assert_msg(fabs(v - c[k].want) <= c[k].tol, "%s = %.17g, want %.17g", c[k].name, v, c[k].want);
    }
    ck_assert_double_gt(H("stress"), 0.0);
    done(s);
}
END_TEST

START_TEST(history_energies_of_a_released_arc_under_gravity)
{
    /* oscill released from its arc in the dark, with gravity: after 20 steps E_kin is the
     * kinetic energy of the nodal velocities, 1/2 int rho A |v|^2 dS (v linear per element)
     * + 1/2 sum rho I l_i omega_i^2 (l_i the tributary length); E_tot - E_kin - E_el is the
     * potential rho A g sum l_i y_i of the nodes; and the energy-conserving step (rho_inf = 1) keeps E_tot
     * at its start, EI kappa0^2 L/2 + rho A g sum l_i y_i of the exact arc. */
    static lce_params pp;
    lce_params *p = &pp;
    load(p, "oscill");
    const char *const sets[] = {"J=0", "t_end=0.01", "dt_out=0.01", "n_s=12", "gravity=9.81", "rho_inf=1", NULL};
    for (int i = 0; sets[i]; i++) set(p, sets[i]);
    lce_split *s = lce_split_alloc(p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    read_table(tmpdir, "history", &TH);
    rm_tmp();
    const lce_rod *r = s->rod;
    const double rA = p->rho * lce_area(p), rI = p->rho * lce_inertia(p), g = p->gravity;
    const double k0 = p->tip_angle0 / p->L;
    double ek = 0.0, eg = 0.0, eg0 = 0.0;
    for (int i = 0; i <= s->n_s; i++) {
        double l = 0.5 * ((i > 0 ? s->S[i] - s->S[i - 1] : 0.0) + (i < s->n_s ? s->S[i + 1] - s->S[i] : 0.0));
        eg += rA * g * l * r->y[i];
        eg0 += rA * g * l * (1.0 - cos(k0 * s->S[i])) / k0;
        ek += 0.5 * rI * l * r->omega[i] * r->omega[i];
    }
    for (int e = 0; e < s->n_s; e++) {
        double dS = s->S[e + 1] - s->S[e];
        double ax = r->vx[e], ay = r->vy[e], bx = r->vx[e + 1], by = r->vy[e + 1];
        ek += rA * dS * (ax * ax + ay * ay + ax * bx + ay * by + bx * bx + by * by) / 6.0;
    }
    const double E0 = 0.5 * p->E * lce_inertia(p) * k0 * k0 * p->L + eg0;
    fprintf(stderr, "released arc under gravity at 0.01 s: E_kin %.9e J (from the velocities %.9e), "
            "E_el %.6e, E_grav %.6e (from the nodes %.6e), E_tot %.9e (start %.9e); relative "
            "differences %.1e %.1e %.1e\n", H("E_kin"), ek, H("E_el"), H("E_tot") - H("E_kin") - H("E_el"),
            eg, H("E_tot"), E0, fabs(H("E_kin") - ek) / H("E_kin"),
            fabs(H("E_tot") - H("E_kin") - H("E_el") - eg) / fabs(eg), fabs(H("E_tot") - E0) / fabs(E0));
    ck_assert_double_gt(H("E_kin"), 0.1 * fabs(E0));
    ck_assert_double_le(fabs(H("E_kin") - ek), 1e-14 * H("E_kin"));              /* measured 1e-16 */
    ck_assert_double_le(fabs(H("E_tot") - H("E_kin") - H("E_el") - eg), 1e-14 * fabs(eg));
    ck_assert_double_le(fabs(H("E_grav") - eg), 1e-14 * fabs(eg));
    ck_assert_double_le(fabs(H("E_tot") - E0), 1e-12 * fabs(E0));                 /* 2e-14 */
    lce_split_free(s);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("columns");
    TCase *tc = tcase_create("known states");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, history_columns_clamped_free_spontaneous_arc);
    tcase_add_test(tc, history_columns_clamped_clamped_stress_and_energy);
    tcase_add_test(tc, history_energies_of_a_released_arc_under_gravity);
    suite_add_tcase(su, tc);
    return check_run(su);
}
