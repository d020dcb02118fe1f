/* linalg/spd: CHOLMOD factor and solve against a dense reference, shifts,
 * a matrix that is not positive definite, malformed patterns, and that the
 * serial guard leaves the caller's OpenMP and OpenBLAS settings as found. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "linalg/spd.h"

#include <SuiteSparse_config.h>
#include <stdint.h>
#include <stdio.h>
#include <sys/wait.h>
#include <unistd.h>

#ifdef ELSA_TEST_OPENMP
#include <omp.h>
#endif
#ifdef ELSA_TEST_OPENBLAS
void openblas_set_num_threads(int num_threads);
int openblas_get_num_threads(void);
#endif

/* The path-graph Laplacian of n nodes plus d I: tridiagonal, SPD for d > 0. */
static elsa_spd *path_laplacian(int32_t n, double d)
{
    int32_t *pairs = malloc(sizeof(int32_t) * 2 * (size_t)n), *cp = NULL, *ri = NULL;
    for (int32_t i = 0; i + 1 < n; i++) {
        pairs[2 * i] = i + 1; /* lower triangle on purpose: either is accepted */
        pairs[2 * i + 1] = i;
    }
    assert_int_equal(elsa_spd_pattern(NULL, n, n - 1, pairs, &cp, &ri), ELSA_OK);
    elsa_spd *s = NULL;
    assert_int_equal(elsa_spd_alloc(NULL, n, cp, ri, &s), ELSA_OK);
    elsa_free(cp);
    elsa_free(ri);
    free(pairs);
    double *A = elsa_spd_values(s);
    for (int32_t i = 0; i < n; i++) {
        A[elsa_spd_slot(s, i, i)] = d + (i > 0) + (i + 1 < n);
        if (i + 1 < n)
            A[elsa_spd_slot(s, i + 1, i)] = -1;
    }
    return s;
}

#if SUITESPARSE_MAIN_VERSION < 7
static long own_calls;
static void *own_malloc(size_t n)
{
    own_calls++;
    return malloc(n);
}

/* In a child process (the allocator is installed once per process): the
 * first elsa_spd_alloc puts elsa's huge-page wrappers into SuiteSparse's
 * allocator, whose big blocks then come 2 MiB-aligned (calloc's zeroed, and
 * freed by free()), unless the program had installed an allocator of its
 * own, which is kept and used. */
static int allocator_child(int own)
{
    if (own)
        SuiteSparse_config.malloc_func = own_malloc;
    elsa_spd *s = NULL;
    int32_t cp[2] = {0, 1}, ri[1] = {0};
    if (elsa_spd_alloc(NULL, 1, cp, ri, &s) != ELSA_OK)
        return 1;
    elsa_spd_free(&s);
    if (own)
        return SuiteSparse_config.malloc_func == own_malloc && own_calls > 0 &&
                       SuiteSparse_config.calloc_func == calloc
                   ? 0
                   : 2;
    if (SuiteSparse_config.malloc_func == malloc || SuiteSparse_config.calloc_func == calloc)
        return 3;
    const size_t big = (size_t)5 << 20;
    unsigned char *a = SuiteSparse_malloc(big, 1), *b = SuiteSparse_calloc(big, 1);
    unsigned char *c = SuiteSparse_malloc(100, 1);
    if (!a || !b || !c || (uintptr_t)a % ((uintptr_t)2 << 20) || (uintptr_t)b % ((uintptr_t)2 << 20))
        return 4;
    for (size_t q = 0; q < big; q++)
        if (b[q])
            return 5;
    memset(a, 1, big);
    SuiteSparse_free(a);
    SuiteSparse_free(b);
    SuiteSparse_free(c);
    return 0;
}
#endif

static void test_allocator(void **state)
{
    (void)state;
#if SUITESPARSE_MAIN_VERSION < 7
    for (int own = 0; own < 2; own++) {
        fflush(NULL);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0)
            _exit(allocator_child(own));
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        assert_true(WIFEXITED(status));
        assert_int_equal(WEXITSTATUS(status), 0);
    }
#else
    skip();
#endif
}

/* The pattern of random pairs (either triangle, duplicates, some rows with
 * many entries) against a dense boolean reference: the upper triangle, each
 * column's rows sorted and unique, the diagonal always there. */
static void test_pattern(void **state)
{
    (void)state;
    for (int c = 0; c < 3; c++) {
        const int32_t n = c == 0 ? 1 : c == 1 ? 7 : 300;
        const int64_t np = c == 0 ? 0 : c == 1 ? 40 : 6000;
        int32_t *pairs = malloc(sizeof(int32_t) * 2 * (size_t)(np + 1));
        unsigned char *ref = calloc((size_t)n * (size_t)n, 1);
        uint64_t st = 17 + (uint64_t)c;
        for (int64_t k = 0; k < np; k++) {
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            int32_t a = (int32_t)((st >> 33) % (uint64_t)n);
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            /* a third of the pairs in column 0's or row n-1's neighbourhood */
            int32_t b = k % 3 ? (int32_t)((st >> 33) % (uint64_t)n) : n - 1;
            pairs[2 * k] = a;
            pairs[2 * k + 1] = b;
            ref[(size_t)(a < b ? b : a) * (size_t)n + (size_t)(a < b ? a : b)] = 1;
        }
        for (int32_t j = 0; j < n; j++)
            ref[(size_t)j * (size_t)n + (size_t)j] = 1;
        int32_t *cp = NULL, *ri = NULL;
        assert_int_equal(elsa_spd_pattern(NULL, n, np, pairs, &cp, &ri), ELSA_OK);
        assert_int_equal(cp[0], 0);
        for (int32_t j = 0; j < n; j++) {
            int32_t want = 0;
            for (int32_t i = 0; i < n; i++)
                want += ref[(size_t)j * (size_t)n + (size_t)i];
            assert_int_equal(cp[j + 1] - cp[j], want);
            for (int32_t q = cp[j]; q < cp[j + 1]; q++) {
                assert_true(ri[q] <= j);
                assert_true(ref[(size_t)j * (size_t)n + (size_t)ri[q]]);
                if (q > cp[j])
                    assert_true(ri[q] > ri[q - 1]);
            }
            assert_int_equal(ri[cp[j + 1] - 1], j); /* the diagonal, last */
        }
        elsa_free(cp);
        elsa_free(ri);
        free(pairs);
        free(ref);
    }
}

static void test_solve(void **state)
{
    (void)state;
    const int32_t n = 400;
    elsa_spd *s = path_laplacian(n, 0.01);
    assert_int_equal(elsa_spd_size(s), n);
    assert_int_equal(elsa_spd_nnz(s), 2 * n - 1);
    assert_int_equal(elsa_spd_slot(s, 0, 5), -1);
    double *x = malloc(sizeof(double) * 2 * n), *b = malloc(sizeof(double) * 2 * n);
    for (int32_t i = 0; i < 2 * n; i++) /* two right-hand sides: A x_true */
        x[i] = sin(0.1 * i) + (i >= n);
    for (int k = 0; k < 2; k++)
        for (int32_t i = 0; i < n; i++) {
            const double *xk = x + k * n;
            double di = 0.01 + (i > 0) + (i + 1 < n);
            b[k * n + i] = di * xk[i] - (i > 0 ? xk[i - 1] : 0) - (i + 1 < n ? xk[i + 1] : 0);
        }
    double *y = malloc(sizeof(double) * 2 * n);
    assert_int_equal(elsa_spd_solve(NULL, s, 1, b, y), ELSA_EUSAGE); /* not factored */
    assert_int_equal(elsa_spd_factor(NULL, s, 0.0), ELSA_OK);
    assert_true(elsa_spd_factor_nnz(s) >= 2 * n - 1);
    assert_true(elsa_spd_factor_flops(s) > 0);
    assert_int_equal(elsa_spd_solve(NULL, s, 2, b, y), ELSA_OK);
    for (int32_t i = 0; i < 2 * n; i++)
        assert_double_equal(y[i], x[i], 1e-9);
    /* a shift: (A + I) y = b has y != x, and A y + y = b */
    assert_int_equal(elsa_spd_factor(NULL, s, 1.0), ELSA_OK);
    assert_int_equal(elsa_spd_solve(NULL, s, 1, b, y), ELSA_OK);
    for (int32_t i = 0; i < n; i++) {
        double di = 1.01 + (i > 0) + (i + 1 < n);
        double r = di * y[i] - (i > 0 ? y[i - 1] : 0) - (i + 1 < n ? y[i + 1] : 0) - b[i];
        assert_double_equal(r, 0.0, 1e-10);
    }
    free(x);
    free(b);
    free(y);
    elsa_spd_free(&s);
    assert_null(s);
    elsa_spd_free(&s);
}

/* (L + I) kron B for the gx x gy grid Laplacian L and a 3 x 3 SPD B: a
 * pattern of 3 x 3 blocks, allocated blocked (block) or not (1), ordered as
 * asked. */
static elsa_spd *grid_blocks_ordered(int32_t gx, int32_t gy, int32_t block,
                                     elsa_spd_ordering ordering)
{
    static const double B[9] = {4, 1, 0.5, 1, 3, 0.25, 0.5, 0.25, 2};
    const int32_t m = gx * gy, n = 3 * m;
    int32_t *pairs = malloc(sizeof(int32_t) * 2 * 9 * 3 * (size_t)m), *cp = NULL, *ri = NULL;
    int64_t k = 0;
    for (int32_t v = 0; v < m; v++) {
        int32_t nb[3] = {v, v % gx + 1 < gx ? v + 1 : -1, v + gx < m ? v + gx : -1};
        for (int q = 0; q < 3; q++)
            for (int a = 0; a < 3 && nb[q] >= 0; a++)
                for (int c = 0; c < 3; c++) {
                    pairs[2 * k] = 3 * v + a;
                    pairs[2 * k + 1] = 3 * nb[q] + c;
                    k++;
                }
    }
    assert_int_equal(elsa_spd_pattern(NULL, n, k, pairs, &cp, &ri), ELSA_OK);
    elsa_spd *s = NULL;
    assert_int_equal(elsa_spd_alloc_ordered(NULL, n, block, cp, ri, ordering, &s), ELSA_OK);
    elsa_free(cp);
    elsa_free(ri);
    free(pairs);
    double *A = elsa_spd_values(s);
    for (int32_t v = 0; v < m; v++) {
        int32_t x = v % gx, y = v / gx;
        double deg = (x > 0) + (x + 1 < gx) + (y > 0) + (y + 1 < gy);
        int32_t nb[3] = {v, x + 1 < gx ? v + 1 : -1, v + gx < m ? v + gx : -1};
        for (int q = 0; q < 3; q++)
            for (int a = 0; a < 3 && nb[q] >= 0; a++)
                for (int c = 0; c < 3; c++) {
                    int32_t i = 3 * v + a, j = 3 * nb[q] + c;
                    if (q == 0 && j < i)
                        continue; /* the diagonal block's lower half is the same slot */
                    A[elsa_spd_slot(s, i, j)] = (q == 0 ? deg + 1 : -1) * B[3 * a + c];
                }
    }
    return s;
}

static elsa_spd *grid_blocks(int32_t gx, int32_t gy, int32_t block)
{
    return grid_blocks_ordered(gx, gy, block, ELSA_SPD_ORDER_AUTO);
}

/* Either ordering asked for (METIS on a small system, AMD on one where AUTO
 * takes METIS) solves the same system to the same answer; an unknown one is
 * refused. */
static void test_orderings(void **state)
{
    (void)state;
    const int32_t sizes[2][2] = {{12, 10}, {90, 80}};
    for (int c = 0; c < 2; c++) {
        elsa_spd *s[3];
        const elsa_spd_ordering ord[3] = {ELSA_SPD_ORDER_AUTO, ELSA_SPD_ORDER_AMD,
                                          ELSA_SPD_ORDER_METIS};
        const int32_t n = 3 * sizes[c][0] * sizes[c][1];
        double *b = malloc(sizeof(double) * (size_t)n), *y[3];
        for (int32_t i = 0; i < n; i++)
            b[i] = sin(0.11 * i);
        for (int o = 0; o < 3; o++) {
            s[o] = grid_blocks_ordered(sizes[c][0], sizes[c][1], 3, ord[o]);
            y[o] = malloc(sizeof(double) * (size_t)n);
            assert_int_equal(elsa_spd_factor(NULL, s[o], 0.0), ELSA_OK);
            assert_int_equal(elsa_spd_solve(NULL, s[o], 1, b, y[o]), ELSA_OK);
        }
        /* AUTO is AMD below 20,000 unknowns, METIS above: the same factor */
        assert_int_equal(elsa_spd_factor_nnz(s[0]), elsa_spd_factor_nnz(s[n < 20000 ? 1 : 2]));
        for (int o = 1; o < 3; o++)
            for (int32_t i = 0; i < n; i++)
                assert_true(fabs(y[o][i] - y[0][i]) <= 1e-10 * (1 + fabs(y[0][i])));
        for (int o = 0; o < 3; o++) {
            elsa_spd_free(&s[o]);
            free(y[o]);
        }
        free(b);
    }
    int32_t cp[2] = {0, 1}, ri[1] = {0};
    elsa_spd *s = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_spd_alloc_ordered(ctx, 1, 1, cp, ri, (elsa_spd_ordering)7, &s),
                     ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "unknown ordering 7"));
    assert_null(s);
    elsa_context_free(&ctx);
}

/* The blocked ordering (AMD for a small grid, METIS for n >= 20000) solves
 * the same system to the same answer with no more fill than the plain one. */
static void test_blocked(void **state)
{
    (void)state;
    const int32_t sizes[2][2] = {{20, 20}, {90, 80}};
    for (int c = 0; c < 2; c++) {
        const int32_t gx = sizes[c][0], gy = sizes[c][1], n = 3 * gx * gy;
        elsa_spd *s1 = grid_blocks(gx, gy, 1), *s3 = grid_blocks(gx, gy, 3);
        assert_int_equal(elsa_spd_factor(NULL, s1, 0.0), ELSA_OK);
        assert_int_equal(elsa_spd_factor(NULL, s3, 0.0), ELSA_OK);
        double *b = malloc(sizeof(double) * (size_t)n), *y1 = malloc(sizeof(double) * (size_t)n);
        double *y3 = malloc(sizeof(double) * (size_t)n);
        for (int32_t i = 0; i < n; i++)
            b[i] = cos(0.37 * i);
        assert_int_equal(elsa_spd_solve(NULL, s1, 1, b, y1), ELSA_OK);
        assert_int_equal(elsa_spd_solve(NULL, s3, 1, b, y3), ELSA_OK);
        double d = 0, ymax = 0;
        for (int32_t i = 0; i < n; i++) {
            d = fmax(d, fabs(y1[i] - y3[i]));
            ymax = fmax(ymax, fabs(y1[i]));
        }
        print_message("n %d: factor nnz %lld plain, %lld blocked; solutions differ by %.3g\n", n,
                      (long long)elsa_spd_factor_nnz(s1), (long long)elsa_spd_factor_nnz(s3), d);
        assert_true(d <= 1e-10 * ymax);
        assert_true(elsa_spd_factor_nnz(s3) <= 1.2 * elsa_spd_factor_nnz(s1));
        free(b);
        free(y1);
        free(y3);
        elsa_spd_free(&s1);
        elsa_spd_free(&s3);
    }
    /* a block size that does not divide n */
    int32_t cp[4] = {0, 1, 2, 3}, ri[3] = {0, 1, 2};
    elsa_spd *s = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_spd_alloc_blocked(ctx, 3, 2, cp, ri, &s), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "block size 2 does not divide n = 3"));
    assert_null(s);
    elsa_context_free(&ctx);
}

static void test_not_positive_definite(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    elsa_spd *s = path_laplacian(50, -0.5);
    assert_int_equal(elsa_spd_factor(ctx, s, 0.0), ELSA_ENUMERIC);
    assert_non_null(strstr(elsa_context_message(ctx), "not positive definite"));
    int rc = elsa_spd_factor(ctx, s, 1.0); /* the shift repairs it */
    if (rc)
        print_message("%s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    elsa_spd_free(&s);
    /* malformed patterns */
    const int32_t cp[3] = {0, 1, 2}, ri_missing_diag[2] = {0, 0};
    assert_int_equal(elsa_spd_alloc(ctx, 2, cp, ri_missing_diag, &s), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "column 1"));
    assert_int_equal(elsa_spd_alloc(ctx, 0, cp, ri_missing_diag, &s), ELSA_EUSAGE);
    assert_null(s);
    elsa_context_free(&ctx);
}

/* CHOLMOD's OpenMP loops and OpenBLAS run serially inside elsa (spd.c);
 * whatever the caller had set comes back. */
static void test_thread_settings_restored(void **state)
{
    (void)state;
    elsa_spd *s = path_laplacian(3000, 0.1);
#ifdef ELSA_TEST_OPENMP
    omp_set_dynamic(0);
    omp_set_num_threads(3);
    omp_set_max_active_levels(2);
#endif
#ifdef ELSA_TEST_OPENBLAS
    openblas_set_num_threads(2);
    int blas = openblas_get_num_threads();
#endif
    assert_int_equal(elsa_spd_factor(NULL, s, 0.0), ELSA_OK);
    double *b = calloc(3000, sizeof(double));
    b[7] = 1;
    assert_int_equal(elsa_spd_solve(NULL, s, 1, b, b), ELSA_OK);
    assert_true(b[7] > 0);
#ifdef ELSA_TEST_OPENMP
    assert_int_equal(omp_get_dynamic(), 0);
    assert_int_equal(omp_get_max_threads(), 3);
    assert_int_equal(omp_get_max_active_levels(), 2);
#endif
#ifdef ELSA_TEST_OPENBLAS
    assert_int_equal(openblas_get_num_threads(), blas);
#endif
    free(b);
    elsa_spd_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_allocator),
        cmocka_unit_test(test_pattern),
        cmocka_unit_test(test_solve),
        cmocka_unit_test(test_blocked),
        cmocka_unit_test(test_orderings),
        cmocka_unit_test(test_not_positive_definite),
        cmocka_unit_test(test_thread_settings_restored),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
