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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lengths_and_angles),
        cmocka_unit_test(test_squared_and_extrapolation),
        cmocka_unit_test(test_bad_weights),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
