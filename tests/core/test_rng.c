/* Tests of core/rng.h: the streams are pinned (reference values), seeds
 * repeat, uniforms and normals have the right range and moments. */
#include "testutil.h"

#include <math.h>

static void test_splitmix64_reference(void **state)
{
    (void)state;
    /* Vigna's splitmix64.c from state 0. */
    uint64_t s = 0;
    assert_true(elsa_splitmix64(&s) == 0xe220a8397b1dcdafULL);
    assert_true(elsa_splitmix64(&s) == 0x6e789e6aa1b965f4ULL);
    assert_true(elsa_splitmix64(&s) == 0x06c45d188009454fULL);
    s = 0;
    assert_true(elsa_splitmix64_uniform(&s) == (double)(0xe220a8397b1dcdafULL >> 11) * 0x1.0p-53);
}

static void test_xoshiro_reference(void **state)
{
    (void)state;
    elsa_rng r;
    elsa_rng_seed(&r, 2385);
    assert_true(elsa_rng_next(&r) == 0xb045b974e5520fb8ULL);
    assert_true(elsa_rng_next(&r) == 0xdff7c5e2f7981d47ULL);
    assert_true(elsa_rng_next(&r) == 0xd4a07718d443cda0ULL);
    /* the normal through libm: equal to rounding */
    assert_double_equal(elsa_rng_normal(&r), 0x1.36735c1b3d7cdp+1, 1e-14);
}

static void test_rng(void **state)
{
    (void)state;
    elsa_rng a, b;
    elsa_rng_seed(&a, 42);
    elsa_rng_seed(&b, 42);
    for (int i = 0; i < 100; i++)
        assert_true(elsa_rng_next(&a) == elsa_rng_next(&b));
    elsa_rng_seed(&b, 43);
    assert_false(elsa_rng_next(&a) == elsa_rng_next(&b));
    double m = 0, m2 = 0, umin = 1, umax = 0;
    const int n = 200000;
    for (int i = 0; i < n; i++) {
        double z = elsa_rng_normal(&a), u = elsa_rng_uniform(&a);
        m += z, m2 += z * z;
        umin = fmin(umin, u), umax = fmax(umax, u);
    }
    m /= n, m2 /= n;
    assert_double_equal(m, 0.0, 0.01);
    assert_double_equal(m2, 1.0, 0.015);
    assert_true(umin >= 0 && umin < 1e-3 && umax < 1 && umax > 1 - 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_splitmix64_reference),
        cmocka_unit_test(test_xoshiro_reference),
        cmocka_unit_test(test_rng),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
