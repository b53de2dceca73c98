/* test_accuracy.c -- the shipped answers against the full model (issue 11): the bend scene
 * at its defaults against the model with every shortcut off and every discretization
 * parameter refined, and each shortcut against the model it replaces, on the same
 * discretization, with the error its comment in the code claims. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "heat.h"
#include "photochem.h"
#include "split.h"
#include "util_check.h"
#include "util_scene.h"

typedef table_t hist_t;

static int col(const hist_t *h, const char *name) { return table_col(h, name); }

/* Run data/SCENE.scene with the settings (NULL-terminated) into a scratch directory;
 * its history into h. */
static void run_hist(const char *scene, const char *const *sets, hist_t *h, lce_split **keep)
{
    lce_params p;
    load(&p, scene);
    for (int i = 0; sets && sets[i]; i++) set(&p, sets[i]);
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    mk_tmp();
    ck_assert_int_eq(run_into(s, tmpdir, NULL), LCE_OK);
    read_table(tmpdir, "history", h);
    rm_tmp();
    if (keep) *keep = s;
    else lce_split_free(s);
}

/* max over the rows of |column a - column b| */
static double col_diff(const hist_t *a, const hist_t *b, const char *name)
{
    ck_assert_int_eq(a->n, b->n);
    int c = col(a, name);
    double m = 0.0;
    for (int i = 0; i < a->n; i++) m = fmax(m, fabs(a->v[i][c] - b->v[i][c]));
    return m;
}

/* max over the rows of |tip_a - tip_b| / L (the rows must be at the same times) */
static double tip_diff(const hist_t *a, const hist_t *b, double L, double *t_at)
{
    ck_assert_int_eq(a->n, b->n);
    int x = col(a, "tip_x"), y = col(a, "tip_y");
    double m = 0.0;
    for (int i = 0; i < a->n; i++) {
        ck_assert_double_eq_tol(a->v[i][0], b->v[i][0], 1e-12);
        double d = hypot(a->v[i][x] - b->v[i][x], a->v[i][y] - b->v[i][y]) / L;
        if (d > m) { m = d; if (t_at) *t_at = a->v[i][0]; }
    }
    return m;
}

static hist_t HA, HB;

/* the full model: every shortcut off, every discretization parameter refined */
static const char *const FULL[] = {"heat_model=cn", "quad_s=1", "n_s=160", "n_z=32", "dt=0.0125",
                                   "rtol=1e-6", "atol=1e-10", "split_tol=1e-9", NULL};

START_TEST(bend_defaults_within_1e5_of_the_full_model)
{
    /* issue 11: the shipped bend scene within 1e-4 L (better 1e-5 L) of the full model over
     * the whole 30 s.  The uniform lumped heat model it used dropped the thermal curvature:
     * 1.27e-4 L at 0.05 s.  Measured now 3.5e-6 L (the dt = 0.05 s steps and n_z = 6). */
    double t_at = 0.0;
    run_hist("bend", NULL, &HA, NULL);
    run_hist("bend", FULL, &HB, NULL);
    double e = tip_diff(&HA, &HB, 5e-3, &t_at);
    fprintf(stderr, "bend defaults vs full model: max tip error %.3e L at t = %g s\n", e, t_at);
    ck_assert_double_le(e, 1e-5);
}
END_TEST

START_TEST(two_scale_heat_against_cn_in_the_coupled_bend)
{
    /* Same discretization, fine steps (dt = 0.0125: the time error is common): the
     * two-scale heat model (auto) against CN.  What it drops is the lag of the profile,
     * lag = t_diff Gamma J/pi^2 = 4.1e-5 of the thermal curvature.  The closed-form rod's
     * tip angle is the integral of the spontaneous curvature, so the thermal curvature's
     * share of it is the tip angle of both effects minus chemical alone (the uniform
     * lumped model of before dropped exactly that): bound 2 lag x that share.  Tip
     * position: measured 3.3e-9 L, bound 1e-8 L. */
    const char *const qs[] = {"dt=0.0125", NULL};
    const char *const cn[] = {"dt=0.0125", "heat_model=cn", NULL};
    const char *const ch[] = {"dt=0.0125", "effects=chemical", NULL};
    lce_split *s = NULL;
    run_hist("bend", qs, &HA, &s);
    ck_assert_int_eq(s->ht->lumped, 1);
    ck_assert_int_gt(s->ht->n_acc_qs, 10 * s->ht->n_acc_cn);
    double lag = s->ht->lag;
    lce_split_free(s);
    run_hist("bend", cn, &HB, NULL);
    double e = tip_diff(&HA, &HB, 5e-3, NULL), eth = col_diff(&HA, &HB, "tip_theta");
    run_hist("bend", ch, &HA, NULL);
    double th = col_diff(&HA, &HB, "tip_theta");
    fprintf(stderr, "coupled bend, dt = 0.0125: two-scale vs CN: tip %.3e L, tip angle %.3e rad; "
            "thermal share of the tip angle %.3e rad, lag %.3e: bound %.3e rad\n", e, eth, th,
            lag, 2 * lag * th);
    ck_assert_double_ge(th, 1e-4);
    ck_assert_double_le(eth, 2 * lag * th);
    ck_assert_double_le(e, 1e-8);
}
END_TEST

START_TEST(heat_choice_follows_the_physics_not_the_dt_setting)
{
    /* h = 50 um: t_diff = 0.025 s, lag 1.0e-3 > 1e-4, so CN for every dt setting; the
     * answers for dt = 0.5 (steps of dt_out = 0.05 are taken), 0.01 and 0.005 differ by
     * the time error only (second order: 0.01 -> 0.005 measured 2.2e-8 L; it jumped by
     * 1.3e-4 L when the choice read the dt setting).  h = 20 um (lag 1.6e-4): CN too;
     * the two-scale model forced there is within 2e-7 L of it (measured 5.8e-8). */
    /* decay = off: the heat model's time error alone (the relaxation's own step error,
     * 2e-7 L here, is test_photochem's) */
    const char *const a[] = {"h=50e-6", "dt=0.01", "decay=off", NULL};
    const char *const b[] = {"h=50e-6", "dt=0.005", "decay=off", NULL};
    const char *const c[] = {"h=50e-6", "dt=0.5", "decay=off", NULL};
    lce_split *s = NULL;
    run_hist("bend", a, &HA, &s);
    ck_assert_int_eq(s->ht->lumped, 0);
    lce_split_free(s);
    run_hist("bend", b, &HB, &s);
    ck_assert_int_eq(s->ht->lumped, 0);
    lce_split_free(s);
    double e1 = tip_diff(&HA, &HB, 5e-3, NULL);
    run_hist("bend", c, &HA, &s);
    ck_assert_int_eq(s->ht->lumped, 0);
    lce_split_free(s);
    double e2 = tip_diff(&HA, &HB, 5e-3, NULL);
    const char *const d[] = {"h=20e-6", NULL};
    const char *const e[] = {"h=20e-6", "heat_model=lumped", NULL};
    run_hist("bend", d, &HA, &s);
    ck_assert_int_eq(s->ht->lumped, 0);
    lce_split_free(s);
    run_hist("bend", e, &HB, NULL);
    double e3 = tip_diff(&HA, &HB, 5e-3, NULL);
    fprintf(stderr, "h = 50 um: dt 0.01 vs 0.005 %.3e L, dt 0.5 vs 0.005 %.3e L; h = 20 um: "
            "two-scale vs CN %.3e L\n", e1, e2, e3);
    ck_assert_double_le(e1, 1e-7);
    ck_assert_double_le(e2, 5e-7);
    ck_assert_double_le(e3, 2e-7);
}
END_TEST

START_TEST(no_heat_stage_with_chemical_effects_drops_nothing)
{
    /* effects = chemical runs no heat stage: T enters the model only through eq. (1),
     * whose thermal term chemical drops, so the shape equals both effects with C_th = 0
     * to the last bit. */
    const char *const a[] = {"effects=chemical", NULL};
    const char *const b[] = {"C_th=0", NULL};
    lce_split *s = NULL;
    run_hist("bend", a, &HA, &s);
    ck_assert_ptr_null(s->ht);
    lce_split_free(s);
    run_hist("bend", b, &HB, NULL);
    double e = tip_diff(&HA, &HB, 5e-3, NULL);
    fprintf(stderr, "effects = chemical vs both with C_th = 0: %.3g L\n", e);
    ck_assert_double_eq(e, 0.0);
}
END_TEST

/* max over the run of |kappa_s_probe - ref| / max |ref kappa_s_probe| */
static double kappa_rel(const hist_t *a, const hist_t *b)
{
    int c = col(a, "kappa_s_probe");
    double e = 0.0, m = 0.0;
    for (int i = 0; i < a->n; i++) {
        e = fmax(e, fabs(a->v[i][c] - b->v[i][c]));
        m = fmax(m, fabs(b->v[i][c]));
    }
    return e / m;
}

START_TEST(nz_warnings_tell_the_truth)
{
    /* The n_z warnings quote a measured error model (photochem.c, heat.c): check it on
     * runs it was not fitted on, against n_z = 64 -- the quoted error within a factor 2.5
     * of the measured one (the thermal one: at most 2.5 times below it), and the n_z it
     * asks for meeting the target (1e-4 of the curvature; 1e-4 L on the tip for the
     * thermal part).  Measured: 7.5e-4 said 3.8e-4; 1.9e-3 said 1.8e-3; 1.4e-4 L said
     * up to 7.1e-4 L; at the n_z asked for 2.7e-5, 3.6e-5, 1.1e-5 L. */
    struct { const char *h, *eff, *J; int nz; } c[] = {
        {"h=50e-6", "effects=chemical", "J=400", 6},   /* bleaching front, chemical */
        {"h=150e-6", "effects=both", "J=400", 8},
        {"h=10e-6", "effects=thermal", "J=40000", 4},  /* the thermal part */
    };
    for (size_t k = 0; k < sizeof c / sizeof *c; k++) {
        char nz[32], nzr[32];
        const char *ref[] = {c[k].h, c[k].eff, c[k].J, "n_z=64", NULL};
        run_hist("bend", ref, &HB, NULL);
        lce_params p;
        load(&p, "bend");
        set(&p, c[k].h);
        set(&p, c[k].eff);
        set(&p, c[k].J);
        snprintf(nz, sizeof nz, "n_z=%d", c[k].nz);
        set(&p, nz);
        const int thermal = p.effects == LCE_FX_THERMAL;
        const double said = thermal ? lce_heat_nz_tip_error(&p, c[k].nz) : lce_photo_nz_error(&p, c[k].nz);
        int need = 0;
        if (thermal)
            for (need = c[k].nz; 2.0 * lce_heat_nz_tip_error(&p, need) > 1e-4; need++) {}
        else
            need = lce_photo_nz_needed(&p, 1e-4);
        lce_split *s = lce_split_alloc(&p, NULL);
        const lce_warnings *w = lce_split_warnings(s);
        int warned = 0;
        for (int i = 0; i < w->n; i++) warned |= strstr(w->msg[i], "is coarse") != NULL;
        ck_assert_msg(warned, "%s %s: no n_z warning", c[k].h, nz);
        lce_split_free(s);
        const char *run[] = {c[k].h, c[k].eff, c[k].J, nz, NULL};
        run_hist("bend", run, &HA, NULL);
        double got = thermal ? tip_diff(&HA, &HB, 5e-3, NULL) : kappa_rel(&HA, &HB);
        snprintf(nzr, sizeof nzr, "n_z=%d", need);
        const char *rec[] = {c[k].h, c[k].eff, c[k].J, nzr, NULL};
        run_hist("bend", rec, &HA, NULL);
        double at_need = thermal ? tip_diff(&HA, &HB, 5e-3, NULL) : kappa_rel(&HA, &HB);
        fprintf(stderr, "n_z warning, %s %s %s %s: said %.2e, measured %.2e (%s); at the n_z = %d "
                "it asks for: %.2e\n", c[k].h, c[k].eff, c[k].J, nz, said, got,
                thermal ? "L on the tip" : "of the curvature", need, at_need);
        ck_assert_double_le(got, 2.5 * said);
        /* the thermal model is a bound (the thermal curvature of the unbleached start; at
         * J = 4e4 the first output row, 0.05 s, is already well bleached: 0.19 of it) */
        if (!thermal) ck_assert_double_ge(got, said / 2.5);
        ck_assert_double_le(at_need, 1e-4);
    }
}
END_TEST

/* A variant against the full model, the discretization chosen from tol (the scene file's
 * n_s = 6, n_z = 6 are floors): the tip error over the 30 s, and the same variant with
 * tol = 0 (the scene file's discretization as it is), which missed the target. */
static void variant(const char *kv, int ns_want, int nz_want, double measured, double before)
{
    const char *const var[] = {kv, NULL};
    const char *full[16];
    int k = 0;
    for (; FULL[k]; k++) full[k] = FULL[k];
    full[k++] = kv;
    full[k] = NULL;
    lce_split *s = NULL;
    run_hist("bend", var, &HA, &s);
    const lce_params *q = lce_split_params(s);
    const int ns = q->n_s, nz = q->n_z;
    lce_split_free(s);
    run_hist("bend", full, &HB, NULL);
    double e = tip_diff(&HA, &HB, 5e-3, NULL);
    const char *const off[] = {kv, "tol=0", NULL};
    run_hist("bend", off, &HA, NULL);
    double e0 = tip_diff(&HA, &HB, 5e-3, NULL);
    fprintf(stderr, "bend %s: n_s %d, n_z %d chosen from tol = 1e-4: tip %.3e L against the full model "
            "(tol = 0, the scene file's 6 and 6: %.3e L)\n", kv, ns, nz, e, e0);
    ck_assert_int_eq(ns, ns_want);
    ck_assert_int_eq(nz, nz_want);
    ck_assert_double_le(e, fmin(2.0 * measured, 1e-4));
    ck_assert_double_ge(e0, 0.5 * before);
}

START_TEST(gravity_refines_the_newton_fallback)
{
    /* gravity: Newton (2nd order) replaces the order-4 closed form; n_s from its order and
     * the turning bound's parts (light 1.2 rad, the weight 0.32 rad: (0.16 x 1.2 + 0.28 x
     * 0.32)^2 / n_s^2): 40 elements, one cross-section each (quad_s 2 -> 1).  Measured
     * 2.9e-5 L (at 29, the earlier model's choice, 3.9e-5; 6 elements, two sections: 1.1e-3). */
    variant("gravity=9.81", 40, 6, 2.9e-5, 1.1e-3);
}
END_TEST

START_TEST(thick_beams_get_the_layers_of_their_optical_thickness)
{
    /* h/d = 6.25 and 25: n_z 10 and 22 from the bleaching front's error model.  Measured
     * 1.5e-5 and 5.1e-6 L (at the scene's n_z = 6: 3.2e-4 and 1.3e-3 L). */
    variant("h=50e-6", 6, 10, 1.5e-5, 3.2e-4);
    variant("h=200e-6", 6, 22, 5.1e-6, 1.3e-3);
}
END_TEST

START_TEST(a_coarse_n_s_set_on_the_command_line_is_said)
{
    /* n_s set on the command line is taken as it is; the warning quotes the error model
     * (Newton: (A_L Th_l + A_G Th_g)^2 / n_s^2, 2.2e-3 L at 6 elements) and names the n_s
     * that meets tol.  Against the full model (the scene's two sections kept with n_s):
     * measured 1.10e-3 L, below what is said (the model is an upper envelope) and within
     * 5x of it. */
    const char *const var[] = {"gravity=9.81", "n_s=6", NULL};
    lce_split *s = NULL;
    run_hist("bend", var, &HA, &s);
    const lce_warnings *w = lce_split_warnings(s);
    int warned = 0;
    for (int i = 0; i < w->n; i++) warned |= strstr(w->msg[i], "n_s = 6 is coarse") && strstr(w->msg[i], "n_s >= 40");
    ck_assert_int_eq(lce_split_params(s)->n_s, 6);
    const double th = lce_split_turning(lce_split_params(s)), said = lce_split_ns_error(lce_split_params(s), 6, 2);
    lce_split_free(s);
    ck_assert_msg(warned, "no n_s warning");
    const char *full[16];
    int k = 0;
    for (; FULL[k]; k++) full[k] = FULL[k];
    full[k++] = "gravity=9.81";
    full[k] = NULL;
    run_hist("bend", full, &HB, NULL);
    double e = tip_diff(&HA, &HB, 5e-3, NULL);
    fprintf(stderr, "bend gravity=9.81 n_s=6 (set): warned, said %.3e L (turning %.3f rad), measured %.3e L\n",
            said, th, e);
    ck_assert_double_le(e, said);
    ck_assert_double_ge(e, said / 5.0);
}
END_TEST

/* tol's n_s where the beam curls (issue 21 item 5): for each kind of variant, the accuracy
 * delivered at tol's choice against the same variant refined to 384 elements (the n_s error
 * alone: dt and n_z are 4e-8 L there), and the error model against the error measured at a
 * coarse n_s set on the command line (an upper envelope: within 1x .. 5x above it). */
START_TEST(tol_holds_under_large_turning_shade_and_tip_loads)
{
    static const struct {
        const char *what, *kv[5];
        int probe, order;
    } c[] = {
        {"shipped bend, smooth incidence", {"t_end=8", NULL}, 4, 4},
        {"C_ch = 3e-2, grazing", {"C_ch=3e-2", "t_end=16", NULL}, 6, 4},
        {"C_ch = 1.5e-2, shadow", {"C_ch=1.5e-2", "shadow=on", "t_end=6", NULL}, 6, 4},
        {"tip force", {"tip_force_y=-3e-6", "t_end=4", NULL}, 8, 2},
        {"tip mass", {"tip_mass=3e-7", "gravity=9.81", "t_end=4", NULL}, 8, 2},
    };
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        const char *v[8];
        int k = 0;
        for (; c[i].kv[k]; k++) v[k] = c[i].kv[k];
        lce_split *s = NULL;
        v[k] = NULL;
        run_hist("bend", v, &HA, &s);
        const int ns = lce_split_params(s)->n_s;
        lce_split_free(s);
        v[k] = "n_s=384";
        v[k + 1] = NULL;
        static hist_t ref;
        run_hist("bend", v, &ref, NULL);
        const double e = tip_diff(&HA, &ref, 5e-3, NULL);
        char probe[32];
        snprintf(probe, sizeof probe, "n_s=%d", c[i].probe);
        v[k] = probe;
        run_hist("bend", v, &HB, &s);
        const double said = lce_split_ns_error(lce_split_params(s), c[i].probe, c[i].order);
        lce_split_free(s);
        const double ep = tip_diff(&HB, &ref, 5e-3, NULL);
        fprintf(stderr, "bend %s: n_s %d chosen, tip %.3e L from n_s = 384; at n_s = %d said %.3e, measured %.3e L\n",
                c[i].what, ns, e, c[i].probe, said, ep);
        ck_assert_double_le(e, 1e-4);
        ck_assert_double_le(ep, said);
        ck_assert_double_ge(ep, said / 5.0);
    }
}
END_TEST

/* The time error alone: a variant as the program runs it (into HA) against the same
 * variant with dt-refined steps (ref_steps, into HB: rtol = 1e-8, atol = 1e-12, dt =
 * 2.5e-4 s for bend, 1e-3 s for photostress; n_s, n_z as chosen for both): bend's tip [L],
 * photostress's stress history [of its last value].  The chosen (or set) dt into *dt, a
 * "dt = ... is coarse" warning into *warned. */
static void ref_steps(const char *scene, const char *const *var)
{
    const char *ref[16];
    int k = 0;
    for (; var[k]; k++) ref[k] = var[k];
    ref[k++] = strcmp(scene, "bend") ? "dt=1e-3" : "dt=2.5e-4";
    ref[k++] = "rtol=1e-8";
    ref[k++] = "atol=1e-12";
    ref[k] = NULL;
    run_hist(scene, ref, &HB, NULL);
}

static double time_error(const char *scene, const char *const *var, double *dt, int *warned)
{
    lce_split *s = NULL;
    run_hist(scene, var, &HA, &s);
    *dt = lce_split_params(s)->dt;
    const lce_warnings *w = lce_split_warnings(s);
    *warned = 0;
    for (int i = 0; i < w->n; i++)
        if (strstr(w->msg[i], "is coarse for the cis kinetics")) {
            *warned = 1;
            fprintf(stderr, "  warning: %s\n", w->msg[i]);
        }
    lce_split_free(s);
    if (!strcmp(scene, "bend")) return tip_diff(&HA, &HB, 5e-3, NULL);
    const int c = col(&HB, "stress");
    return col_diff(&HA, &HB, "stress") / fabs(HB.v[HB.n - 1][c]);
}

START_TEST(fast_cis_kinetics_get_their_step)
{
    /* decay = on: the cis update's step error model (split_tol.c: KT_TIP Theta dt^2 Gamma J
     * (Gamma J + 1/tau) on the tip, KT_STRESS dt^2 Gamma J (Gamma J + 1/tau) on the stress)
     * lowers the scene's dt = 0.05 s where the kinetics are fast.  Measured time errors:
     * bend J = 4e4 (t_end 0.5 s): dt 9.7e-4 s, 1.69e-5 L (the scene's dt, its adaptive
     * steps: 1.01e-4 L); bend h = 50 um, J = 4000 (t_end 3 s): dt 0.011 s, 2.42e-5 L (the
     * scene's dt: 5.15e-4 L, the controller does not see the bleaching front's lag);
     * photostress h = 50 um, J = 4000 (t_end 10 s): dt 0.0067 s (the heat coupling
     * KT_HEAT; 0.019 s before it, 4.12e-5), 1.72e-5 of the stress (the scene's dt: 2.15e-4).
     * (The ceiling then follows the kinetics: lce_split_dt_follow, from dt/sqrt(3).)  A dt
     * set on the command line is taken as it is, and said. */
    static const struct { const char *sc, *a, *b, *c; double dt, e, e_set; } v[] = {
        {"bend", "J=40000", "t_end=0.5", NULL, 9.7e-4, 1.69e-5, 1.01e-4},
        {"bend", "h=50e-6", "J=4000", "t_end=3", 0.011, 2.42e-5, 5.15e-4},
        {"photostress", "h=50e-6", "J=4000", "t_end=10", 0.0067, 1.72e-5, 2.15e-4},
    };
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        const char *const var[] = {v[i].a, v[i].b, v[i].c, NULL};
        double dt, dt_set;
        int warned, warned_set;
        ref_steps(v[i].sc, var);
        double e = time_error(v[i].sc, var, &dt, &warned);
        const char *const var_set[] = {"dt=0.05", v[i].a, v[i].b, v[i].c, NULL};
        double e_set = time_error(v[i].sc, var_set, &dt_set, &warned_set);
        fprintf(stderr, "%s %s %s: dt %.3g s chosen from tol = 1e-4: time error %.3e; "
                "--set dt=0.05: %.3e, %swarned\n", v[i].sc, v[i].a, v[i].b, dt, e, e_set,
                warned_set ? "" : "not ");
        ck_assert_double_le(e, fmin(1.5 * v[i].e, 0.5e-4));
        ck_assert_double_ge(e_set, 0.8 * v[i].e_set);
        ck_assert_double_eq_tol(dt, v[i].dt, 1e-12);
        ck_assert_int_eq(warned, 0);
        ck_assert_double_eq_tol(dt_set, 0.05, 1e-15);
        ck_assert_int_eq(warned_set, 1);
    }
}
END_TEST

/* Issue 21 item 3.  (a) The coupling term: clamped-clamped, the heat source of eq. (4)
 * follows the bleaching, and with it the thermal stress (KT_HEAT, split_tol.c).
 * photostress J = 4e4 over its first two pulses against fixed steps of 5e-5 s (n_z =
 * 32, CN heat: 1.3e-7 from 2.5e-5 s): at tol's choice 5.1e-5 of the saturation; at the
 * old ceiling (1.9e-3 s, set: warned now) 3.1e-4.  (b) The ceiling follows the kinetics'
 * actual rate (lce_split_dt_follow): once the beam has saturated the step grows back to
 * the scene's.  bend J = 4e4 over 3 s against dt-refined steps: within 5e-5 L in < 1/4
 * of the steps the fixed ceiling took (30 s: 819 steps, was 31222; 1.7e-5 L). */
START_TEST(the_ceiling_holds_the_heat_coupling_and_follows_the_kinetics)
{
    const char *const run[] = {"J=4e4", "t_end=2.4", NULL};
    const char *const old[] = {"J=4e4", "t_end=2.4", "dt=1.9e-3", NULL};
    const char *const ref[] = {"J=4e4", "t_end=2.4", "dt=5e-5", "adapt=off", "n_z=32", "heat_model=cn", NULL};
    run_hist("photostress", ref, &HB, NULL);
    double dt;
    int warned, warned_old;
    const double e = time_error("photostress", run, &dt, &warned);
    const double e_old = time_error("photostress", old, &dt, &warned_old);
    fprintf(stderr, "photostress J = 4e4, two pulses: %.3e of the stress at tol's choice, %.3e at the "
            "old ceiling 1.9e-3 s (%swarned)\n", e, e_old, warned_old ? "" : "not ");
    ck_assert_double_le(e, 1e-4);
    ck_assert_double_ge(e_old, 2e-4);
    ck_assert_int_eq(warned, 0);
    ck_assert_int_eq(warned_old, 1);

    const char *const bend[] = {"J=40000", "t_end=3", NULL};
    ref_steps("bend", bend);
    lce_split *s = NULL;
    run_hist("bend", bend, &HA, &s);
    lce_split_stats st;
    lce_split_get_stats(s, &st);
    const double dt_fixed = lce_split_params(s)->dt;
    lce_split_free(s);
    const double eb = tip_diff(&HA, &HB, 5e-3, NULL);
    fprintf(stderr, "bend J = 4e4, 3 s: %.3e L in %ld steps (the fixed ceiling %.2g s: %.0f)\n", eb, st.steps,
            dt_fixed, 3.0 / dt_fixed);
    ck_assert_double_le(eb, 5e-5);
    ck_assert_double_lt((double)st.steps, 0.25 * 3.0 / dt_fixed);
}
END_TEST

START_TEST(the_heat_stage_keeps_tol_at_photostress_j1000)
{
    /* photostress J = 1000 runs CN heat (the two-scale lag bound fails) at the scene's
     * dt = 0.05 s: x = dt 2 G_b/(rho c_s h) = 0.125 on the slow mode, whose smooth dt^2
     * error the controller does not see; the split's substeps (x <= 0.032 at tol = 1e-4,
     * split_tol.c) take it within tol.  Two pulses (t_end 2.4 s), the time error alone
     * against dt-refined steps: measured 5.63e-5 of the last stress at the scene's dt (no
     * substeps: 2.78e-4); since the heat coupling (KT_HEAT, issue 21) tol lowers dt to
     * 0.027 s: 3.45e-5. */
    const char *const var[] = {"J=1000", "t_end=2.4", NULL};
    double dt;
    int warned;
    ref_steps("photostress", var);
    const double e = time_error("photostress", var, &dt, &warned);
    fprintf(stderr, "photostress J=1000 t_end 2.4 s: time error %.3e of the last stress (tol 1e-4)\n", e);
    ck_assert_double_le(e, 8e-5);
    ck_assert_double_eq(dt, 0.027);
}
END_TEST

START_TEST(the_scene_defaults_keep_their_step)
{
    /* bend and photostress (Gamma J = 0.4 /s) need <= 0.097 s and 0.19 s: their dt =
     * 0.05 s stays, and with it the regress record; dynamics keep theirs. */
    static const char *const sc[] = {"bend", "photostress", "oscill"};
    static const double dt[] = {0.05, 0.05, 5e-4};
    for (int i = 0; i < 3; i++) {
        lce_params p, q;
        load(&p, sc[i]);
        char buf[512];
        lce_warnings w;
        lce_warn_init(&w);
        ck_assert_int_eq(lce_split_choose(&p, &q, &w, buf, sizeof buf), LCE_OK);
        fprintf(stderr, "%s: %s\n", sc[i], buf);
        ck_assert_double_eq(q.dt, dt[i]);
        ck_assert_double_eq(q.rtol, p.rtol);
        ck_assert_int_eq(w.n, 0);
        ck_assert_ptr_nonnull(strstr(buf, i < 2 ? "dt 0.05 s kept" : "dynamics"));
    }
}
END_TEST

static int warned_period(const char *scene, const char *const *sets)
{
    lce_split *s = NULL;
    run_hist(scene, sets, &HA, &s);
    const lce_warnings *w = lce_split_warnings(s);
    int hit = 0;
    for (int i = 0; i < w->n; i++)
        if (strstr(w->msg[i], "inertia = on: the first bending mode's")) {
            hit = 1;
            /* the longest message the program writes (lce_warn.h): whole, not cut */
            ck_assert_uint_lt(strlen(w->msg[i]), LCE_WARN_LEN - 1);
            ck_assert_ptr_nonnull(strstr(w->msg[i], "set"));
            fprintf(stderr, "%s: %s\n", scene, w->msg[i]);
        }
    lce_split_free(s);
    return hit;
}

START_TEST(dynamics_that_miss_the_frequency_target_say_so)
{
    /* bend with inertia = on: an undamped vibration (amplitude 4.3e-3 L, 18.7 Hz) whose
     * phase drifts with the period errors of the steps and of the elements.  With adapt = on
     * tol takes n_s and dt (split_tol.c: t_end = 1 s, 53 elements, 1.9e-4 s): no warning.
     * Keys set on the command line are taken, and said when the tip bound misses tol:
     * 12 elements (0.1221/12^2 = 8.5e-4: ~5e-4 L), adapt = off with 1e-4 s steps on the
     * scene's 6 elements (3.4e-3: ~2e-3 L), or adaptive steps up to 1e-3 s on 100 elements
     * (the steps' part alone).  oscill at its defaults (adapt = off in the
     * scene, fixed 5e-4 s steps, graded mesh: frequency 1.7e-4 against the full model)
     * is judged on the frequency target only, and meets it. */
    const char *const bi[] = {"inertia=on", "t_end=1", NULL};
    const char *const os[] = {"t_end=1", NULL};
    const char *const bt[] = {"inertia=on", "t_end=1", "n_s=12", NULL};
    const char *const bs[] = {"inertia=on", "t_end=1", "adapt=off", "dt=1e-4", NULL};
    const char *const bd[] = {"inertia=on", "t_end=1", "n_s=100", "dt=1e-3", NULL};
    const char *const bok[] = {"inertia=on", "t_end=0.2", "adapt=off", "dt=1e-4", "n_s=48", NULL};
    ck_assert_int_eq(warned_period("bend", bi), 0);
    ck_assert_int_eq(warned_period("bend", bt), 1);
    ck_assert_int_eq(warned_period("bend", bs), 1);
    ck_assert_int_eq(warned_period("bend", bd), 1);
    ck_assert_int_eq(warned_period("bend", bok), 0);
    ck_assert_int_eq(warned_period("oscill", os), 0);
}
END_TEST

START_TEST(a_long_dynamic_choice_says_its_cost)
{
    /* bend with inertia = on over its 30 s: tol's choice (290 elements, 3.5e-5 s: 8.6e5
     * steps, measured 394 s of CPU) says so, naming tol; over 1 s (53, 1.9e-4 s: 0.5 s) it
     * does not, nor where the keys are set on the command line. */
    static const char *const t_end[] = {"t_end=30", "t_end=1", "t_end=30"};
    for (int i = 0; i < 3; i++) {
        lce_params p, q;
        load(&p, "bend");
        set(&p, "inertia=on");
        set(&p, t_end[i]);
        if (i == 2) { set(&p, "n_s=290"); set(&p, "dt=3.5e-5"); }
        char buf[512];
        lce_warnings w;
        lce_warn_init(&w);
        ck_assert_int_eq(lce_split_choose(&p, &q, &w, buf, sizeof buf), LCE_OK);
        fprintf(stderr, "bend inertia = on %s: %s%s%s\n", t_end[i], buf, w.n ? "; warned: " : "", w.n ? w.msg[0] : "");
        ck_assert_int_eq(w.n, i == 0);
        if (i == 0) {
            ck_assert_int_eq(q.n_s, 290);
            ck_assert_double_eq_tol(q.dt, 3.5e-5, 1e-18);
            ck_assert_ptr_nonnull(strstr(w.msg[0], "s of CPU"));
            ck_assert_ptr_nonnull(strstr(w.msg[0], "1/tol"));
        }
    }
}
END_TEST

START_TEST(a_release_says_its_higher_modes)
{
    /* bend in the dark released from tip_angle0 = -0.05 (an arc, 0.025 L): 10 % of it
     * goes to the modes above the first (the third, 327 Hz, 1.7 %), whose phase tol's
     * choice does not count; it says so, "up to ~5e-03 L more".  Over 0.3 s at that choice
     * (the steps' and elements' share for the first mode) against the run refined 2x in
     * both: measured above tol, below what is said. */
    const char *const run[] = {"inertia=on", "t_end=0.3", "dt_out=1e-3", "J=0", "tip_angle0=-0.05", NULL};
    lce_split *s = NULL;
    run_hist("bend", run, &HA, &s);
    const lce_params *q = lce_split_params(s);
    const lce_warnings *w = lce_split_warnings(s);
    double said = -1.0;
    for (int i = 0; i < w->n; i++)
        if (strstr(w->msg[i], "higher bending modes")) {
            const char *u = strstr(w->msg[i], "expect up to ~");
            ck_assert_ptr_nonnull(u);
            said = atof(u + strlen("expect up to ~"));
            fprintf(stderr, "%s\n", w->msg[i]);
        }
    char ns[32], dt[48];
    snprintf(ns, sizeof ns, "n_s=%d", 2 * q->n_s);
    snprintf(dt, sizeof dt, "dt=%.17g", 0.5 * q->dt);
    const double L = q->L, tol = q->tol;
    lce_split_free(s);
    const char *const ref[] = {"inertia=on", "t_end=0.3", "dt_out=1e-3", "J=0", "tip_angle0=-0.05", ns, "quad_s=1", dt, NULL};
    run_hist("bend", ref, &HB, NULL);
    const double meas = tip_diff(&HA, &HB, L, NULL);
    fprintf(stderr, "bend released, 0.3 s: %.3e L from the run refined 2x (tol %g, said up to %.0e more)\n", meas, tol,
            said);
    ck_assert_double_gt(said, 0.0);
    ck_assert_double_gt(meas, tol);
    ck_assert_double_le(meas, said);
}
END_TEST

START_TEST(the_vibration_bound_holds_the_light_onset)
{
    /* The amplitude tol's choice rests on (split_tol.c: the chemical curvature's rate at
     * t = 0+ over w1, plus the thermal gradient's whole curvature, times the lit lever):
     * bend's tip with inertia = on against the quasi-static run on the same elements,
     * 0.5 s (9 periods), where the phase errors are small.  Measured 4.31e-3 L (the first
     * mode takes 0.89 of v0/w1, the exact w1 is 1.5 % below Rayleigh's) against the bound
     * 4.8e-3 L. */
    const char *const dyn[] = {"inertia=on", "t_end=0.5", "dt_out=1e-3", "n_s=48", "adapt=off", "dt=1e-4", NULL};
    const char *const qs[] = {"t_end=0.5", "dt_out=1e-3", "n_s=48", NULL};
    lce_split *s = NULL;
    run_hist("bend", dyn, &HA, &s);
    const double L = lce_split_params(s)->L, bound = lce_split_vib_amplitude(lce_split_params(s));
    lce_split_free(s);
    run_hist("bend", qs, &HB, NULL);
    const double meas = tip_diff(&HA, &HB, L, NULL);
    fprintf(stderr, "bend onset: vibration %.3e L, bound %.3e L (ratio %.3f)\n", meas, bound, bound / meas);
    ck_assert_double_le(meas, bound);
    ck_assert_double_le(bound, 1.2 * meas);
    /* Pulsed at 1.5 periods on, 1.5 off: every edge's kick adds in phase (7 edges in
     * 0.5 s; the bound counts 2 ceil(t_end/period) = 8): measured 2.7e-2 L, bound 3.8e-2. */
    char on[48], off[48];
    const double P = 1.5 / 18.65;
    snprintf(on, sizeof on, "pulse_on=%.17g", P);
    snprintf(off, sizeof off, "pulse_off=%.17g", P);
    const char *const pdyn[] = {"inertia=on", "t_end=0.5", "dt_out=1e-3", "n_s=48", "adapt=off", "dt=1e-4", on, off, NULL};
    const char *const pqs[] = {"t_end=0.5", "dt_out=1e-3", "n_s=48", on, off, NULL};
    run_hist("bend", pdyn, &HA, &s);
    const double pbound = lce_split_vib_amplitude(lce_split_params(s));
    lce_split_free(s);
    run_hist("bend", pqs, &HB, NULL);
    const double pmeas = tip_diff(&HA, &HB, L, NULL);
    fprintf(stderr, "bend pulsed in resonance: vibration %.3e L, bound %.3e L (ratio %.3f)\n", pmeas, pbound,
            pbound / pmeas);
    ck_assert_double_le(pmeas, pbound);
    ck_assert_double_le(pbound, 1.5 * pmeas);
}
END_TEST

START_TEST(the_shortened_bend_with_inertia_keeps_tol)
{
    /* bend with inertia = on over 2 s (37 periods): the run tol chooses (75 elements,
     * 1.3e-4 s) against one refined twice in both (150, 6.5e-5 s: its own error, from a
     * 4x run, 1.8e-5 L).  Measured 2.7e-5 L against the bound A w1 t (period errors) of
     * 5e-5 L; the first mode's part ~1e-5 L (the steps' and the elements' period errors
     * have opposite signs), the rest the second mode (117 Hz, 1.4 % of the amplitude,
     * whose phase error the bound does not count). */
    const char *const run[] = {"inertia=on", "t_end=2", "dt_out=0.002", NULL};
    const char *const ref[] = {"inertia=on", "t_end=2", "dt_out=0.002", "n_s=150", "quad_s=1", "dt=6.5e-5", NULL};
    lce_split *s = NULL;
    run_hist("bend", run, &HA, &s);
    const lce_params *q = lce_split_params(s);
    const double amp = lce_split_vib_amplitude(q), w1 = lce_split_omega1(q), t = lce_split_time(s);
    const double pt = w1 * w1 * s->st.dt3_sum / (12.0 * t), L = q->L, dt = q->dt, tol = q->tol;
    const int n_s = q->n_s;
    const double bound = amp * w1 * t * (pt + lce_split_period_elements(q->n_s));
    lce_split_free(s);
    run_hist("bend", ref, &HB, NULL);
    const double meas = tip_diff(&HA, &HB, L, NULL);
    fprintf(stderr, "bend inertia = on, 2 s (n_s %d, dt %g s chosen): tip error %.3e L against the refined run, "
            "bound %.3e L (ratio %.2f), tol %g\n", n_s, dt, meas, bound, bound / meas, tol);
    ck_assert_double_le(bound, 0.5 * tol * (1.0 + 1e-9));
    ck_assert_double_le(meas, bound);
}
END_TEST

/* T_max, the beam's largest temperature (docs/output.md), on n_s = 6 .. 96 against 192:
 * the history's max error and its observed order, over t_end (adapt = off: the same steps). */
static hist_t HT[6];
static void tmax_errors(const char *t_end, const char *lit, double e[5])
{
    static const char *const ns[6] = {"n_s=6", "n_s=12", "n_s=24", "n_s=48", "n_s=96", "n_s=192"};
    for (int k = 0; k < 6; k++) {
        const char *const sets[] = {ns[k], t_end, "adapt=off", lit ? lit : "lit_to=1",
                                    lit ? "alpha=0.6" : "alpha=0", NULL};
        run_hist("bend", sets, &HT[k], NULL);
    }
    for (int k = 0; k < 5; k++) e[k] = col_diff(&HT[k], &HT[5], "T_max");
    fprintf(stderr, "bend %s %s: max |T_max - T_max(n_s = 192)| [K], n_s = 6 .. 96:", t_end, lit ? lit : "");
    for (int k = 0; k < 5; k++) fprintf(stderr, " %.3e", e[k]);
    fprintf(stderr, "; orders");
    for (int k = 0; k < 4; k++) fprintf(stderr, " %.2f", log2(e[k] / e[k + 1]));
    fprintf(stderr, "\n");
}

START_TEST(t_max_is_the_beams_maximum_to_third_order)
{
    /* The sections alone (the old T_max) missed the end's value by the slope times the
     * first section's distance: first order, 0.336 K on n_s = 6 over 30 s, 0.0087 K over 3 s
     * (second order there: the clamp is the hottest point and T is flat at it).  The
     * quadratic through three sections, extrapolated to the end or maximized between them:
     * measured over 3 s (the clamp) 1.6e-4, 1.0e-5, 6.6e-7, 4.1e-8, 2.4e-9 K, order 3.9 ..
     * 4.1; over 10 s (an interior maximum near the tip from 7.5 s on) 2.1e-2, 7.0e-3,
     * 1.1e-3, 6.5e-5, 4.6e-6 K: order 1.6, 2.7 before the peak is resolved, then 4.1, 3.8.
     * The linear extrapolation instead: 3.2e-2 .. 9.5e-5 K over 3 s, order 2.  A lit edge
     * is an end too (no conduction along S): lit_to = 0.5 with the light at alpha = 0.6
     * over 10 s, 3.4e-2, 6.5e-3, 1.9e-3, 1.5e-4, 8.4e-6 K (order 2.4, 1.8, 3.7, 4.1); with
     * the beam's ends alone first order, 6.2e-2 .. 1.3e-3 K. */
    double e[5];
    tmax_errors("t_end=3", NULL, e);
    for (int k = 0; k < 4; k++) ck_assert_double_ge(log2(e[k] / e[k + 1]), 3.0);
    ck_assert_double_le(e[0], 2e-4);
    tmax_errors("t_end=10", NULL, e);
    for (int k = 2; k < 4; k++) ck_assert_double_ge(log2(e[k] / e[k + 1]), 3.0);
    ck_assert_double_le(e[0], 0.03);
    ck_assert_double_le(e[1], 0.01);
    tmax_errors("t_end=10", "lit_to=0.5", e);
    for (int k = 2; k < 4; k++) ck_assert_double_ge(log2(e[k] / e[k + 1]), 3.0);
    ck_assert_double_le(e[1], 0.01);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("accuracy");
    TCase *tc = tcase_create("full model");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, bend_defaults_within_1e5_of_the_full_model);
    tcase_add_test(tc, two_scale_heat_against_cn_in_the_coupled_bend);
    tcase_add_test(tc, heat_choice_follows_the_physics_not_the_dt_setting);
    tcase_add_test(tc, no_heat_stage_with_chemical_effects_drops_nothing);
    tcase_add_test(tc, nz_warnings_tell_the_truth);
    tcase_add_test(tc, gravity_refines_the_newton_fallback);
    tcase_add_test(tc, thick_beams_get_the_layers_of_their_optical_thickness);
    tcase_add_test(tc, a_coarse_n_s_set_on_the_command_line_is_said);
    tcase_add_test(tc, dynamics_that_miss_the_frequency_target_say_so);
    tcase_add_test(tc, the_vibration_bound_holds_the_light_onset);
    tcase_add_test(tc, the_shortened_bend_with_inertia_keeps_tol);
    tcase_add_test(tc, a_release_says_its_higher_modes);
    tcase_add_test(tc, a_long_dynamic_choice_says_its_cost);
    tcase_add_test(tc, fast_cis_kinetics_get_their_step);
    tcase_add_test(tc, the_scene_defaults_keep_their_step);
    tcase_add_test(tc, the_heat_stage_keeps_tol_at_photostress_j1000);
    tcase_add_test(tc, t_max_is_the_beams_maximum_to_third_order);
    suite_add_tcase(su, tc);
    TCase *tt = tcase_create("tol issue21");   /* CK_RUN_CASE="tol issue21": ~15 s */
    tcase_set_timeout(tt, 120);
    tcase_add_test(tt, tol_holds_under_large_turning_shade_and_tip_loads);
    tcase_add_test(tt, the_ceiling_holds_the_heat_coupling_and_follows_the_kinetics);
    suite_add_tcase(su, tt);
    return check_run(su);
}
