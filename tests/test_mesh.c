/* test_mesh.c -- element boundaries: grading ratio, lit edges on nodes, strict order. */
#include <check.h>
#include <math.h>
#include <stdlib.h>

#include "mesh.h"
#include "util_check.h"

START_TEST(uniform_and_graded)
{
    lce_params p;
    lce_params_defaults(&p);
    p.n_s = 40;
    double S[41];
    ck_assert_int_eq(lce_mesh_build(&p, S), LCE_OK);
    for (int k = 0; k <= 40; k++) ck_assert_double_eq_tol(S[k], p.L * k / 40.0, 1e-15);
    p.mesh_grade = 10;
    ck_assert_int_eq(lce_mesh_build(&p, S), LCE_OK);
    double h0 = S[1] - S[0], hn = S[40] - S[39];
    ck_assert_double_eq_tol(hn / h0, 10.0, 1e-9);
    ck_assert(S[40] == p.L);
    for (int k = 1; k < 39; k++) /* geometric: equal ratio of neighbours */
        ck_assert_double_eq_tol((S[k + 1] - S[k]) / (S[k] - S[k - 1]), pow(10.0, 1.0 / 39), 1e-9);
}
END_TEST

START_TEST(lit_edges_on_nodes)
{
    lce_params p;
    lce_params_defaults(&p);
    p.lit_from = 0.45;
    p.lit_to = 0.6;
    double S[200];
    for (int n = 10; n < 150; n += 7) {
        for (double g = 1; g <= 20; g *= 4.4) {
            p.n_s = n;
            p.mesh_grade = g;
            ck_assert_int_eq(lce_mesh_build(&p, S), LCE_OK);
            int a = 0, b = 0;
            for (int k = 0; k <= n; k++) {
                if (fabs(S[k] - 0.45 * p.L) < 1e-15) a = 1;
                if (fabs(S[k] - 0.60 * p.L) < 1e-15) b = 1;
                if (k) ck_assert(S[k] > S[k - 1]);
            }
            ck_assert_msg(a && b, "n_s=%d grade=%g: lit edges not on nodes", n, g);
        }
    }
}
END_TEST

START_TEST(tiny_meshes_stay_ordered)
{
    /* lit part [0.45, 0.60]: one or two elements cannot have nodes on both edges (the
     * contract: no element is partly lit), so the mesh is refused; three can. */
    lce_params p;
    lce_params_defaults(&p);
    p.lit_from = 0.45;
    p.lit_to = 0.6;
    double S[4];
    for (int n = 1; n <= 3; n++) {
        p.n_s = n;
        ck_assert_int_eq(lce_mesh_build(&p, S), n < 3 ? LCE_EARG : LCE_OK);
    }
    ck_assert(S[0] == 0 && S[3] == p.L && S[1] == 0.45 * p.L && S[2] == 0.6 * p.L);
    /* an edge on the boundary needs no node: whole beam lit, any n_s */
    p.lit_from = 0;
    p.lit_to = 1;
    for (int n = 1; n <= 3; n++) {
        p.n_s = n;
        ck_assert_int_eq(lce_mesh_build(&p, S), LCE_OK);
        for (int k = 1; k <= n; k++) ck_assert(S[k] > S[k - 1]);
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("mesh");
    TCase *tc = tcase_create("mesh");
    tcase_add_test(tc, uniform_and_graded);
    tcase_add_test(tc, lit_edges_on_nodes);
    tcase_add_test(tc, tiny_meshes_stay_ordered);
    suite_add_tcase(s, tc);
    return check_run(s);
}
