/* Weighted combinations of lengths and of bending angles on the circle. */
#include "testutil.h"

#include <math.h>
#include <string.h>

static void test_lengths_and_angles(void **s)
{
    (void)s;
    const double L0[3] = {1.0, 2.385, 0.5}, L1[3] = {3.0, 2.385, 1.5};
    const double b0[3] = {0.2, 3.1, NAN}, b1[3] = {0.6, -3.1, NAN};
    const double *L[2] = {L0, L1}, *b[2] = {b0, b1};
    double w[2] = {0.25, 0.75}, Lo[3], bo[3];
    elsa_combine_info info;
    assert_int_equal(elsa_interp_combine(NULL, 3, 2, L, b, w, 0, Lo, bo, &info), ELSA_OK);
    assert_double_equal(Lo[0], 2.5, 1e-15);
    assert_double_equal(Lo[1], 2.385, 1e-15);
    assert_double_equal(bo[0], 0.5, 1e-15);
    /* 3.1 and -3.1 straddle pi: the mean lies near pi, not near 0 */
    double want = remainder(0.25 * 3.1 + 0.75 * (-3.1 + 2 * M_PI), 2 * M_PI);
    assert_double_equal(bo[1], want, 1e-14);
    assert_true(fabs(fabs(bo[1]) - M_PI) < 0.1);
    assert_true(isnan(bo[2]));
    assert_int_equal(info.unwrapped, 1);
    assert_int_equal(info.nonpositive, 0);
    /* the midpoint of two angles straddling pi is pi itself */
    double half[2] = {0.5, 0.5};
    assert_int_equal(elsa_interp_combine(NULL, 3, 2, L, b, half, 0, Lo, bo, NULL), ELSA_OK);
    assert_double_equal(fabs(bo[1]), M_PI, 1e-14);
}

static void test_squared_and_extrapolation(void **s)
{
    (void)s;
    const double L0[2] = {1.0, 1.0}, L1[2] = {2.0, 0.2};
    const double *L[2] = {L0, L1};
    double w[2] = {0.5, 0.5}, Lo[2];
    assert_int_equal(elsa_interp_combine(NULL, 2, 2, L, NULL, w, 1, Lo, NULL, NULL), ELSA_OK);
    assert_double_equal(Lo[0], sqrt(2.5), 1e-15);
    double x[2] = {-1.5, 2.5}; /* extrapolation: edge 0 grows, edge 1 goes negative */
    elsa_combine_info info;
    assert_int_equal(elsa_interp_combine(NULL, 2, 2, L, NULL, x, 0, Lo, NULL, &info), ELSA_OK);
    assert_double_equal(Lo[0], 3.5, 1e-15);
    assert_double_equal(Lo[1], -1.0, 1e-15);
    assert_int_equal(info.nonpositive, 1);
    assert_int_equal(info.first_nonpositive, 1);
}

static void test_bad_weights(void **s)
{
    (void)s;
    const double L0[1] = {1.0};
    const double *L[2] = {L0, L0};
    double Lo[1], bad[2] = {0.5, 0.6}, nan[2] = {NAN, 1.0};
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_interp_combine(ctx, 1, 2, L, NULL, bad, 0, Lo, NULL, NULL), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "sum to 1.1"));
    assert_int_equal(elsa_interp_combine(ctx, 1, 2, L, NULL, nan, 0, Lo, NULL, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_interp_combine(ctx, 1, 0, L, NULL, bad, 0, Lo, NULL, NULL), ELSA_EUSAGE);
    elsa_context_free(&ctx);
}

/* The vertex-space blend aligns every input to the first: a rigidly moved
 * copy blends to the mesh itself; a moved, stretched copy to the halfway
 * stretch. */
static void test_blend_positions(void **state)
{
    (void)state;
    elsa_mesh *m = tu_icosphere(1);
    const int32_t V = m->V;
    const size_t n3 = 3 * (size_t)V;
    double *B = malloc(sizeof(double) * n3), *C = malloc(sizeof(double) * n3);
    double *out = malloc(sizeof(double) * n3);
    const double c = cos(1.1), sn = sin(1.1), R[9] = {1, 0, 0, 0, c, -sn, 0, sn, c};
    const double tr[3] = {2, 3, -1};
    memcpy(B, m->X, sizeof(double) * n3);
    elsa_rigid_apply(V, B, R, tr);
    for (size_t i = 0; i < n3; i++) /* stretched by 1.5 in x, then moved */
        C[i] = m->X[i] * (i % 3 == 0 ? 1.5 : 1.0);
    elsa_rigid_apply(V, C, R, tr);
    const double *X2[2] = {m->X, B}, w2[2] = {0.3, 0.7};
    assert_int_equal(elsa_interp_blend_positions(NULL, V, 2, X2, w2, out), ELSA_OK);
    for (size_t i = 0; i < n3; i++)
        assert_double_equal(out[i], m->X[i], 1e-12);
    const double *X3[3] = {m->X, B, C}, w3[3] = {0.25, 0.25, 0.5};
    assert_int_equal(elsa_interp_blend_positions(NULL, V, 3, X3, w3, out), ELSA_OK);
    for (size_t i = 0; i < n3; i++) /* x: 0.5 x + 0.5 (1.5 x); the stretch is symmetric */
        assert_double_equal(out[i], m->X[i] * (i % 3 == 0 ? 1.25 : 1.0), 1e-9);
    free(B);
    free(C);
    free(out);
    elsa_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_blend_positions),
        cmocka_unit_test(test_lengths_and_angles),
        cmocka_unit_test(test_squared_and_extrapolation),
        cmocka_unit_test(test_bad_weights),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
