/* test_alloc.c -- every allocation failure unwinds cleanly (lce_alloc.h's hook, as Lua's
 * ltests.c): for k = 1, 2, ... the k-th allocation of a constructor (or of reading a
 * scene, or of a run) fails, until one k no longer reaches a failing call.  Each k must
 * give NULL with LCE_ENOMEM (or the documented fallback), release everything it took
 * (lce_alloc_live() back where it was: no leak; valgrind --leak-check=full and ASan agree,
 * see .ci/run), and leave the library usable.  Replaces the address-space-limit test that
 * ASan could not run. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"
#include "lcebeam.h"
#include "linalg.h"
#include "mesh.h"
#include "stability.h"
#include "util_check.h"
#include "util_scene.h"

/* Loop k over the allocations of lce_split_alloc for the scene (with one --set). */
static void split_alloc_loop(const char *scene, const char *kv)
{
    lce_params p;
    load(&p, scene);
    if (kv) set(&p, kv);
    const long live0 = lce_alloc_live();
    long k, calls = 0;
    for (k = 1;; k++) {
        lce_alloc_fail_at(k);
        int rc = 12345;
        lce_split *s = lce_split_alloc(&p, &rc);
        calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        if (s) {
            ck_assert_int_eq(rc, LCE_OK);
            ck_assert_msg(calls < k, "%s: allocation %ld failed but the constructor succeeded", scene, k);
            lce_split_free(s);
            ck_assert_int_eq(lce_alloc_live(), live0);
            break;
        }
        ck_assert_msg(rc == LCE_ENOMEM, "%s: k = %ld: rc %d (%s), want LCE_ENOMEM", scene, k, rc,
                      lce_strerror(rc));
        ck_assert_msg(lce_alloc_live() == live0, "%s: k = %ld: %ld blocks leaked", scene, k,
                      lce_alloc_live() - live0);
    }
    fprintf(stderr, "%s%s%s: lce_split_alloc survives each of its %ld allocations failing\n", scene,
            kv ? " " : "", kv ? kv : "", k - 1);
    ck_assert_int_gt(k, 10);
    /* and the library still works: one step */
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(lce_split_step(s, 0.5 * p.dt, 1), LCE_OK);
    lce_split_free(s);
}

START_TEST(split_alloc_photostress) { split_alloc_loop("photostress", NULL); }
END_TEST

START_TEST(split_alloc_bend) { split_alloc_loop("bend", NULL); }
END_TEST

START_TEST(split_alloc_bend_cn) { split_alloc_loop("bend", "heat_model=cn"); }
END_TEST

START_TEST(split_alloc_oscill) { split_alloc_loop("oscill", NULL); }
END_TEST

START_TEST(stage_constructors)
{
    /* the stages alone, also with the rc pointer left NULL */
    lce_params p;
    load(&p, "photostress");
    const long live0 = lce_alloc_live();
    double S[11];
    ck_assert_int_eq(lce_mesh_build(&p, S), LCE_OK);
    int done = 0;
    for (long k = 1; done != 7; k++) {
        done = 0;
        int rc = 1;
        lce_alloc_fail_at(k);
        lce_rod *r = lce_rod_alloc(&p, S, 10, &rc);
        lce_alloc_fail_at(0);
        if (r) done |= 1, lce_rod_free(r);
        else ck_assert_int_eq(rc, LCE_ENOMEM);
        lce_alloc_fail_at(k);
        lce_photo *ph = lce_photo_alloc(&p, 11, k & 1 ? &rc : NULL);
        lce_alloc_fail_at(0);
        if (ph) done |= 2, lce_photo_free(ph);
        else if (k & 1) ck_assert_int_eq(rc, LCE_ENOMEM);
        lce_alloc_fail_at(k);
        lce_heat *ht = lce_heat_alloc(&p, 11, &rc);
        lce_alloc_fail_at(0);
        if (ht) done |= 4, lce_heat_free(ht);
        else ck_assert_int_eq(rc, LCE_ENOMEM);
        ck_assert_int_eq(lce_alloc_live(), live0);
    }
    /* bad arguments say so */
    int rc = 0;
    ck_assert_ptr_null(lce_rod_alloc(&p, S, 0, &rc));
    ck_assert_int_eq(rc, LCE_EARG);
    ck_assert_ptr_null(lce_photo_alloc(&p, 0, &rc));
    ck_assert_int_eq(rc, LCE_EARG);
    ck_assert_ptr_null(lce_heat_alloc(&p, 0, &rc));
    ck_assert_int_eq(rc, LCE_EARG);
    ck_assert_int_eq(lce_alloc_live(), live0);
}
END_TEST

/* The stability analysis: its constructor, and a whole analysis (the steady state, the
 * linearization, the eigenvalues, a --find with its per-point constructors): each k of
 * the constructor fails with LCE_ENOMEM and no leak; the analysis allocates nothing
 * after it (lce_alloc_calls unchanged), except lce_stab_find, whose points each fail
 * cleanly too. */
START_TEST(stability_alloc)
{
    lce_params p;
    load(&p, "oscill");
    set(&p, "decay=on");
    set(&p, "tau=1");
    set(&p, "damping=0.5");
    set(&p, "alpha=1.2");
    set(&p, "J=1000");
    const long live0 = lce_alloc_live();
    long k;
    for (k = 1;; k++) {
        lce_alloc_fail_at(k);
        int rc = 12345;
        lce_stab *st = lce_stab_alloc(&p, &rc);
        const long calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        if (st) {
            ck_assert_msg(calls < k, "allocation %ld failed but lce_stab_alloc succeeded", k);
            lce_stab_free(st);
            break;
        }
        ck_assert_msg(rc == LCE_ENOMEM, "k = %ld: rc %d", k, rc);
        ck_assert_msg(lce_alloc_live() == live0, "k = %ld: %ld blocks leaked", k, lce_alloc_live() - live0);
    }
    fprintf(stderr, "lce_stab_alloc survives each of its %ld allocations failing\n", k - 1);
    char err[1024];
    lce_stab *st = lce_stab_alloc(&p, NULL);
    ck_assert_ptr_nonnull(st);
    const long c0 = lce_alloc_calls();
    ck_assert_int_eq(lce_stab_steady(st, NULL, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_stab_linearize(st, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_stab_eigen(st, 8, 2), LCE_OK);
    ck_assert_int_eq(lce_alloc_calls(), c0);
    lce_stab_free(st);
    /* the find on a small discretization (the failure paths are the same; every k costs a
     * find up to its failing call) */
    set(&p, "n_s=4");
    set(&p, "n_z=2");
    set(&p, "mesh_grade=1");
    lce_stab_find_opts o;
    lce_stab_find_defaults(&o);
    snprintf(o.key, sizeof o.key, "J");
    o.lo = 500.0;
    o.hi = 1500.0;
    o.points = 3;
    static lce_stab_find_result r;
    for (k = 1;; k++) {
        lce_alloc_fail_at(k);
        int rc = lce_stab_find(&p, &o, &r, err, sizeof err);
        const long calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        ck_assert_msg(lce_alloc_live() == live0, "find, k = %ld: %ld blocks leaked", k, lce_alloc_live() - live0);
        if (calls < k) {
            ck_assert_int_eq(rc, LCE_OK);
            break;
        }
        ck_assert_msg(rc == LCE_ENOMEM, "find, k = %ld: rc %d (%s)", k, rc, err);
    }
    fprintf(stderr, "lce_stab_find survives each of its %ld allocations failing\n", k - 1);
    /* with the error (issue 21): the coarse find on 4 elements, the crossing again on 8 */
    set(&p, "n_s=8");
    for (k = 1;; k++) {
        lce_alloc_fail_at(k);
        int rc = lce_stab_find_err(&p, &o, 0, 1e-3, &r, err, sizeof err);
        const long calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        ck_assert_msg(lce_alloc_live() == live0, "find_err, k = %ld: %ld blocks leaked", k, lce_alloc_live() - live0);
        if (calls < k) {
            ck_assert_int_eq(rc, LCE_OK);
            break;
        }
        ck_assert_msg(rc == LCE_ENOMEM, "find_err, k = %ld: rc %d (%s)", k, rc, err);
    }
    ck_assert_int_eq(r.n_cross, 1);
    ck_assert(isfinite(r.crit_err[0]));   /* the fine solve ran */
    fprintf(stderr, "lce_stab_find_err survives each of its %ld allocations failing\n", k - 1);
    /* the leading eigenvalue on n_s/2 */
    st = lce_stab_alloc(&p, NULL);
    ck_assert_ptr_nonnull(st);
    ck_assert_int_eq(lce_stab_steady(st, NULL, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_stab_linearize(st, err, sizeof err), LCE_OK);
    ck_assert_int_eq(lce_stab_eigen(st, 1, 1), LCE_OK);
    const lce_stab_mode md = lce_stab_modes(st)[0];
    lce_stab_free(st);
    for (k = 1;; k++) {
        double re, im;
        lce_alloc_fail_at(k);
        int rc = lce_stab_mode_coarse(&p, &md, &re, &im);
        const long calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        ck_assert_msg(lce_alloc_live() == live0, "mode_coarse, k = %ld: %ld blocks leaked", k, lce_alloc_live() - live0);
        if (calls < k) {
            ck_assert_int_eq(rc, LCE_OK);
            break;
        }
        ck_assert_msg(rc == LCE_ENOMEM, "mode_coarse, k = %ld: rc %d", k, rc);
    }
}
END_TEST

START_TEST(split_alloc_bad_mesh_is_earg)
{
    /* past validation on purpose: 2 elements cannot put nodes on both lit edges */
    lce_params p;
    load(&p, "photostress");
    p.n_s = 2;
    int rc = 0;
    ck_assert_ptr_null(lce_split_alloc(&p, &rc));
    ck_assert_int_eq(rc, LCE_EARG);
}
END_TEST

START_TEST(scene_reading_and_mesh_check)
{
    /* reading a scene file takes one buffer; the mesh check one array */
    const long live0 = lce_alloc_live();
    lce_params p;
    char err[512];
    lce_params_defaults(&p);
    lce_alloc_fail_at(1);
    int rc = lce_params_read_file(&p, "data/bend.scene", err, sizeof err);
    lce_alloc_fail_at(0);
    fprintf(stderr, "read_file with its buffer failing: %s\n", err);
    ck_assert_int_eq(rc, LCE_ENOMEM);
    ck_assert_ptr_nonnull(strstr(err, "out of memory"));
    ck_assert_int_eq(lce_alloc_live(), live0);
    load(&p, "bend");
    lce_alloc_fail_at(1);
    rc = lce_mesh_validate(&p, err, sizeof err);
    lce_alloc_fail_at(0);
    ck_assert_int_eq(rc, LCE_ENOMEM);
    ck_assert_int_eq(lce_alloc_live(), live0);
}
END_TEST

START_TEST(run_without_memory_for_output)
{
    /* a run allocates only for its output (the folder, the three tables' row buffers, the
     * summary text; none inside the time loop): with any one of them failing the run
     * reports it (no complete run in the folder) and nothing leaks */
    lce_params p;
    load(&p, "bend");
    set(&p, "t_end=1");
    const long live0 = lce_alloc_live();
    mk_tmp();
    long k;
    for (k = 1;; k++) {
        char err[1024];
        static char summary[65536];
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        lce_alloc_fail_at(k);   /* the k-th allocation from here */
        lce_out *o = NULL;
        lce_out_opts oo = {1, NULL, NULL};
        int rc = lce_out_open(&o, tmpdir, &oo, err, sizeof err), fr = LCE_OK;
        if (rc == LCE_OK) {
            rc = lce_split_run(s, o, NULL, NULL, NULL);
            ck_assert_int_ge(lce_split_summary(s, rc, summary, sizeof summary), 0);
            fr = lce_out_finish(o, summary, rc == LCE_OK, err, sizeof err);
            lce_out_close(o);
        } else {
            ck_assert_int_eq(rc, LCE_ENOMEM);
            ck_assert_ptr_null(o);
        }
        long calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        lce_split_free(s);
        ck_assert_int_eq(lce_alloc_live(), live0);
        if (calls < k) {
            ck_assert_int_eq(rc, LCE_OK);
            ck_assert_int_eq(fr, LCE_OK);
            break;
        }
        ck_assert_msg(rc != LCE_OK || fr != LCE_OK, "allocation %ld failed and the run still completed", k);
    }
    fprintf(stderr, "bend run: a clean failure with each of its %ld output allocations failing\n", k - 1);
    ck_assert_int_eq(k - 1, 5);   /* folder, history, shapes, profiles, summary */
    rm_tmp();
}
END_TEST

/* The public API's constructors (include/lcebeam.h): each allocation failing in turn gives
 * LCEBEAM_ENOMEM, no handle (*out NULL) and no leak; then the constructor succeeds. */
typedef int (*api_make)(const void *arg, void **out);
static int mk_scene_new(const void *a, void **o) { (void)a; return lcebeam_scene_new((lcebeam_scene **)o, NULL, 0); }
static int mk_scene_load(const void *a, void **o) { return lcebeam_scene_load(a, (lcebeam_scene **)o, NULL, 0); }
static int mk_scene_builtin(const void *a, void **o) { return lcebeam_scene_load_builtin(a, (lcebeam_scene **)o, NULL, 0); }
static int mk_scene_copy(const void *a, void **o) { return lcebeam_scene_copy(a, (lcebeam_scene **)o); }
static int mk_run(const void *a, void **o) { return lcebeam_run_new(a, (lcebeam_run **)o, NULL, 0); }
static int mk_stab(const void *a, void **o) { return lcebeam_stability_new(a, (lcebeam_stability **)o, NULL, 0); }
static int mk_find(const void *a, void **o)
{
    return lcebeam_find_new(a, "J", 100, 1e4, 0, 3, (lcebeam_find **)o, NULL, 0);
}

/* a fit of zeta on 4 values, two runs' budget: every allocation of the data, the handle,
 * the fit's work and each of its runs */
static int mk_fit(const void *a, void **o)
{
    return lcebeam_fit_new(a, "# t tip_y\n0 0\n1 1e-4\n2 2e-4\n3 3e-4\n", 0, "zeta", 1, 2, (lcebeam_fit **)o, NULL, 0);
}

static void api_loop(const char *what, api_make make, const void *arg, void (*destroy)(void *), long max_k)
{
    const long live0 = lce_alloc_live();
    long k;
    for (k = 1;; k++) {
        if (max_k && k > max_k) {   /* the first max_k only (each try repeats the whole call), then whole */
            void *h = NULL;
            ck_assert_int_eq(make(arg, &h), LCEBEAM_OK);
            destroy(h);
            break;
        }
        void *h = (void *)1;
        lce_alloc_fail_at(k);
        int rc = make(arg, &h);
        long calls = lce_alloc_calls();
        lce_alloc_fail_at(0);
        if (rc == LCEBEAM_OK) {
            ck_assert_ptr_nonnull(h);
            ck_assert_msg(calls < k, "%s: allocation %ld failed but the constructor succeeded", what, k);
            destroy(h);
            break;
        }
        ck_assert_msg(rc == LCEBEAM_ENOMEM, "%s: k = %ld: rc %d (%s), want LCEBEAM_ENOMEM", what, k, rc,
                      lcebeam_strerror(rc));
        ck_assert_msg(h == NULL, "%s: k = %ld: a handle left behind", what, k);
        ck_assert_msg(lce_alloc_live() == live0, "%s: k = %ld: %ld blocks leaked", what, k, lce_alloc_live() - live0);
    }
    ck_assert_int_eq(lce_alloc_live(), live0);
    fprintf(stderr, "%s survives each of its %s%ld allocations failing\n", what, max_k ? "first " : "", k - 1);
}

static void free_scene(void *h) { lcebeam_scene_free(h); }
static void free_run(void *h) { lcebeam_run_free(h); }
static void free_stab(void *h) { lcebeam_stability_free(h); }
static void free_find(void *h) { lcebeam_find_free(h); }
static void free_fit(void *h) { lcebeam_fit_free(h); }

START_TEST(api_constructors)
{
    lcebeam_scene *bend = NULL, *osc = NULL, *sus = NULL;
    ck_assert_int_eq(lcebeam_scene_load_builtin("bend", &bend, NULL, 0), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_load_builtin("oscill", &osc, NULL, 0), LCEBEAM_OK);
    ck_assert_int_eq(lcebeam_scene_load_builtin("oscill_sustained", &sus, NULL, 0), LCEBEAM_OK);
    api_loop("lcebeam_scene_new", mk_scene_new, NULL, free_scene, 0);
    api_loop("lcebeam_scene_load", mk_scene_load, "data/bend.scene", free_scene, 0);
    api_loop("lcebeam_scene_load_builtin", mk_scene_builtin, "oscill", free_scene, 0);
    api_loop("lcebeam_scene_copy", mk_scene_copy, bend, free_scene, 0);
    api_loop("lcebeam_run_new bend", mk_run, bend, free_run, 0);
    api_loop("lcebeam_run_new oscill", mk_run, osc, free_run, 0);
    api_loop("lcebeam_stability_new", mk_stab, sus, free_stab, 0);
    /* --find repeats the analysis at each point (stability_alloc loops over that one) */
    api_loop("lcebeam_find_new", mk_find, sus, free_find, 40);
    ck_assert_int_eq(lcebeam_scene_set(bend, "t_end", "3"), LCEBEAM_OK);
    api_loop("lcebeam_fit_new", mk_fit, bend, free_fit, 0);
    lcebeam_scene_free(bend);
    lcebeam_scene_free(osc);
    lcebeam_scene_free(sus);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("alloc");
    TCase *tc = tcase_create("alloc");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, split_alloc_photostress);
    tcase_add_test(tc, split_alloc_bend);
    tcase_add_test(tc, split_alloc_bend_cn);
    tcase_add_test(tc, split_alloc_oscill);
    tcase_add_test(tc, stage_constructors);
    tcase_add_test(tc, stability_alloc);
    tcase_add_test(tc, split_alloc_bad_mesh_is_earg);
    tcase_add_test(tc, scene_reading_and_mesh_check);
    tcase_add_test(tc, run_without_memory_for_output);
    tcase_add_test(tc, api_constructors);
    suite_add_tcase(su, tc);
    return check_run(su);
}
