/* Tests of the error context and allocator. */
#include "testutil.h"

#include <string.h>

static void test_error_sets_message_and_status(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    assert_non_null(ctx);
    assert_int_equal(elsa_context_status(ctx), ELSA_OK);
    assert_string_equal(elsa_context_message(ctx), "");
    assert_int_equal(elsa_error(ctx, ELSA_EINPUT, "face %d: bad", 17), ELSA_EINPUT);
    assert_int_equal(elsa_context_status(ctx), ELSA_EINPUT);
    assert_string_equal(elsa_context_message(ctx), "face 17: bad");
    assert_int_equal(elsa_error_prefix(ctx, "%s: ", "x.off"), ELSA_EINPUT);
    assert_string_equal(elsa_context_message(ctx), "x.off: face 17: bad");
    /* the context's own message as an argument (it once came out garbled) */
    assert_int_equal(elsa_error(ctx, ELSA_EUSAGE, "--weights: %s", elsa_context_message(ctx)),
                     ELSA_EUSAGE);
    assert_string_equal(elsa_context_message(ctx), "--weights: x.off: face 17: bad");
    elsa_context_clear(ctx);
    assert_int_equal(elsa_context_status(ctx), ELSA_OK);
    assert_string_equal(elsa_context_message(ctx), "");
    elsa_context_free(&ctx);
    assert_null(ctx);
    elsa_context_free(&ctx);   /* NULL-safe twice */
    elsa_context_free(NULL);
}

static void test_null_context_is_tolerated(void **state)
{
    (void)state;
    assert_int_equal(elsa_error(NULL, ELSA_EIO, "x"), ELSA_EIO);
    assert_string_equal(elsa_context_message(NULL), "");
    void *p = elsa_malloc(NULL, 3, 8);
    assert_non_null(p);
    elsa_free(p);
    elsa_free(NULL);
}

static void test_long_message_is_truncated(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    char big[3000];
    memset(big, 'a', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    elsa_error(ctx, ELSA_EINPUT, "%s", big);
    assert_int_equal(strlen(elsa_context_message(ctx)), 1023);
    elsa_error_prefix(ctx, "%s", big);
    assert_int_equal(strlen(elsa_context_message(ctx)), 1023);
    elsa_context_free(&ctx);
}

static void test_allocation_overflow_and_injection(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    assert_null(elsa_malloc(ctx, SIZE_MAX / 2, 4));
    assert_int_equal(elsa_context_status(ctx), ELSA_ENOMEM);
    elsa_context_clear(ctx);
    elsa_context_fail_allocation(ctx, 2, 0);
    void *a = elsa_malloc(ctx, 1, 1);
    void *b = elsa_malloc(ctx, 1, 1);
    void *c = elsa_malloc(ctx, 1, 1);
    assert_non_null(a);
    assert_null(b);
    assert_non_null(c);
    assert_int_equal(elsa_context_status(ctx), ELSA_ENOMEM);
    assert_int_equal(elsa_context_fail_allocation(ctx, 1, 1), 3);
    void *d = elsa_malloc(ctx, 1, 1);
    void *e = elsa_realloc(ctx, c, 10, 1);
    assert_null(d);
    assert_null(e); /* c still valid after a failed realloc */
    elsa_context_fail_allocation(ctx, 0, 0);
    e = elsa_realloc(ctx, c, 10, 1);
    assert_non_null(e);
    elsa_free(a);
    elsa_free(e);
    elsa_context_free(&ctx);
}

/* Large allocations: zeroed like elsa_malloc, aligned to 2 MiB from 2 MiB
 * on (huge pages), refused on overflow and under fault injection. */
static void test_large_allocation(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    const size_t sizes[] = {1, 1000, (size_t)2 << 20, ((size_t)8 << 20) - 3000, (size_t)5 << 20};
    for (size_t i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        unsigned char *p = elsa_malloc_large(ctx, sizes[i], 1);
        assert_non_null(p);
        if (sizes[i] >= (size_t)2 << 20)
            assert_int_equal((uintptr_t)p % ((uintptr_t)2 << 20), 0);
        size_t nonzero = 0;
        for (size_t q = 0; q < sizes[i]; q++)
            nonzero += p[q] != 0;
        assert_int_equal(nonzero, 0);
        memset(p, 0xa5, sizes[i]); /* all of it is the caller's */
        elsa_free(p);
    }
    assert_null(elsa_malloc_large(ctx, SIZE_MAX / 2, 4));
    assert_int_equal(elsa_context_status(ctx), ELSA_ENOMEM);
    elsa_context_clear(ctx);
    for (int big = 0; big < 2; big++) {
        elsa_context_fail_allocation(ctx, 1, 0);
        assert_null(elsa_malloc_large(ctx, big ? (size_t)4 << 20 : 64, 1));
        assert_int_equal(elsa_context_status(ctx), ELSA_ENOMEM);
        elsa_context_clear(ctx);
    }
    elsa_context_free(&ctx);
}

static void test_exit_codes_and_names(void **state)
{
    (void)state;
    assert_int_equal(elsa_exit_code(ELSA_OK), 0);
    assert_int_equal(elsa_exit_code(ELSA_EUSAGE), 1);
    assert_int_equal(elsa_exit_code(ELSA_EINPUT), 2);
    assert_int_equal(elsa_exit_code(ELSA_ENUMERIC), 3);
    assert_int_equal(elsa_exit_code(ELSA_EIO), 4);
    assert_int_equal(elsa_exit_code(ELSA_ENOMEM), 4);
    assert_string_equal(elsa_status_name(ELSA_EINPUT), "input");
    assert_string_equal(elsa_status_name(42), "unknown");
    assert_string_equal(elsa_version(), ELSA_VERSION);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_sets_message_and_status),
        cmocka_unit_test(test_null_context_is_tolerated),
        cmocka_unit_test(test_long_message_is_truncated),
        cmocka_unit_test(test_allocation_overflow_and_injection),
        cmocka_unit_test(test_large_allocation),
        cmocka_unit_test(test_exit_codes_and_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
