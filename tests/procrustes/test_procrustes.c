/* lib/procrustes: invariances, closed forms, the triangle inequality, GPA
 * recovering a known mean, error conditions and allocation failures. */
#include "testutil.h"

#include <math.h>
#include <string.h>

static const elsa_procrustes_type all_types[] = {
    ELSA_PROCRUSTES_FULL, ELSA_PROCRUSTES_PARTIAL, ELSA_PROCRUSTES_RIEMANNIAN,
    ELSA_PROCRUSTES_SIZE_AND_SHAPE, ELSA_PROCRUSTES_RMS};

static void random_config(int32_t k, int m, double *X, uint64_t *st)
{
    for (int i = 0; i < k * m; i++)
        X[i] = 2.385 * (2 * elsa_splitmix64_uniform(st) - 1);
}

/* A rotation (m x m row-major, det +1) from three angles. */
static void rotation(int m, double a, double b, double c, double *R)
{
    if (m == 2) {
        double r[4] = {cos(a), -sin(a), sin(a), cos(a)};
        memcpy(R, r, sizeof r);
        return;
    }
    double cz = cos(a), sz = sin(a), cy = cos(b), sy = sin(b), cx = cos(c), sx = sin(c);
    double r[9] = {cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
                   sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
                   -sy,     cy * sx,                cy * cx};
    memcpy(R, r, sizeof r);
}

/* Y = s X R + t (rows are points). */
static void similarity(int32_t k, int m, const double *X, double s, const double *R,
                       const double *t, double *Y)
{
    for (int32_t p = 0; p < k; p++)
        for (int b = 0; b < m; b++) {
            double v = 0;
            for (int a = 0; a < m; a++)
                v += X[p * m + a] * R[a * m + b];
            Y[p * m + b] = s * v + t[b];
        }
}

static double dist(elsa_procrustes_type type, int reflect, int32_t k, int m, const double *X,
                   const double *Y)
{
    double d = -1;
    elsa_context *ctx = elsa_context_alloc();
    int rc = elsa_procrustes_distance(ctx, type, reflect, k, m, X, Y, &d);
    if (rc)
        print_message("%s\n", elsa_context_message(ctx));
    assert_int_equal(rc, 0);
    elsa_context_free(&ctx);
    return d;
}

static void test_invariance(void **state)
{
    (void)state;
    uint64_t st = 11;
    for (int m = 2; m <= 3; m++) {
        const int32_t k = 17;
        double X[17 * 3], Y[17 * 3], X2[17 * 3], R[9], t[3] = {3.1, -7.2, 0.4};
        random_config(k, m, X, &st);
        random_config(k, m, Y, &st);
        rotation(m, 0.7, -1.3, 2.2, R);
        for (size_t ty = 0; ty < 5; ty++)
            for (int rf = 0; rf <= 1; rf++) {
                double d0 = dist(all_types[ty], rf, k, m, X, Y);
                /* rotation + translation: every distance unchanged */
                similarity(k, m, X, 1.0, R, t, X2);
                assert_double_equal(dist(all_types[ty], rf, k, m, X2, Y), d0, 1e-12);
                assert_double_equal(dist(all_types[ty], rf, k, m, Y, X2), d0, 1e-12);
                /* scaling one input: shape distances unchanged */
                similarity(k, m, X, 3.7, R, t, X2);
                double d1 = dist(all_types[ty], rf, k, m, X2, Y);
                if (all_types[ty] <= ELSA_PROCRUSTES_RIEMANNIAN)
                    assert_double_equal(d1, d0, 1e-12);
                /* scaling both: size-and-shape distances scale */
                double Y2[17 * 3];
                similarity(k, m, X, 0.37, R, t, X2);
                similarity(k, m, Y, 0.37, R, t, Y2);
                double d2 = dist(all_types[ty], rf, k, m, X2, Y2);
                assert_double_equal(d2, all_types[ty] <= ELSA_PROCRUSTES_RIEMANNIAN ? d0 : 0.37 * d0,
                                    1e-12);
            }
        /* reflections: a mirror image is at distance 0 only with reflect */
        memcpy(X2, X, sizeof X2);
        for (int32_t p = 0; p < k; p++)
            X2[p * m] = -X2[p * m];
        for (size_t ty = 0; ty < 5; ty++) {
            assert_double_equal(dist(all_types[ty], 1, k, m, X, X2), 0.0, 1e-12);
            assert_true(dist(all_types[ty], 0, k, m, X, X2) > 0.05);
            assert_double_equal(dist(all_types[ty], 1, k, m, X2, Y),
                                dist(all_types[ty], 1, k, m, X, Y), 1e-12);
        }
    }
}

static void test_identical(void **state)
{
    (void)state;
    uint64_t st = 5;
    const int32_t k = 40;
    double X[40 * 3], Y[40 * 3], R[9], t[3] = {100.5, -2.25, 7};
    random_config(k, 3, X, &st);
    rotation(3, 2.0, 0.3, -0.9, R);
    similarity(k, 3, X, 1.0, R, t, Y);
    for (size_t ty = 0; ty < 5; ty++) {
        assert_true(dist(all_types[ty], 0, k, 3, X, X) <= 1e-14);
        /* the direct residual keeps near-identical shapes at rounding level */
        assert_true(dist(all_types[ty], 0, k, 3, X, Y) <= 1e-12);
    }
    similarity(k, 3, X, 12.5, R, t, Y);
    for (size_t ty = 0; ty <= ELSA_PROCRUSTES_RIEMANNIAN; ty++)
        assert_true(dist(all_types[ty], 0, k, 3, X, Y) <= 1e-12);
    /* the distance matrix agrees with the pairwise function, diagonal 0 */
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_set *s = NULL;
    assert_int_equal(elsa_procrustes_set_alloc(ctx, 3, k, 3, &s), 0);
    double Z[40 * 3];
    random_config(k, 3, Z, &st);
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 0, X), 0);
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 1, Y), 0);
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 2, Z), 0);
    double D[9];
    for (size_t ty = 0; ty < 5; ty++) {
        assert_int_equal(elsa_procrustes_distance_matrix(ctx, s, all_types[ty], 0, D), 0);
        for (int i = 0; i < 3; i++)
            assert_true(D[i * 3 + i] == 0);
        if (all_types[ty] <= ELSA_PROCRUSTES_RIEMANNIAN)
            assert_true(D[1] <= 1e-12);
        assert_double_equal(D[2], dist(all_types[ty], 0, k, 3, X, Z), 1e-13);
        assert_double_equal(D[7], dist(all_types[ty], 0, k, 3, Y, Z), 1e-12);
        assert_true(D[5] == D[7]);
    }
    elsa_procrustes_set_free(&s);
    elsa_procrustes_set_free(&s); /* NULL-safe */
    elsa_context_free(&ctx);
}

static void test_triangle(void **state)
{
    (void)state;
    uint64_t st = 99;
    enum { N = 10, K = 8 };
    double X[N][K * 3];
    for (int i = 0; i < N; i++)
        random_config(K, 3, X[i], &st);
    /* near copies too, so that small distances are tested */
    for (int p = 0; p < K * 3; p++)
        X[1][p] = X[0][p] + 1e-4 * (2 * elsa_splitmix64_uniform(&st) - 1);
    for (int rf = 0; rf <= 1; rf++)
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++)
                for (int l = 0; l < N; l++) {
                    double a = dist(ELSA_PROCRUSTES_RIEMANNIAN, rf, K, 3, X[i], X[j]);
                    double b = dist(ELSA_PROCRUSTES_RIEMANNIAN, rf, K, 3, X[j], X[l]);
                    double c = dist(ELSA_PROCRUSTES_RIEMANNIAN, rf, K, 3, X[i], X[l]);
                    assert_true(c <= a + b + 1e-12);
                    assert_true(a >= 0 && a <= M_PI / 2 + 1e-15);
                }
}

static void test_closed_forms(void **state)
{
    (void)state;
    /* 2D: square (+-1, +-1) against rectangle (+-2, +-1): cos rho = 3 / sqrt 10,
     * so rho = atan(1/3), d_F = 1/sqrt(10), d_S = 2 (the identity is optimal),
     * RMS = 1. */
    const double sq[8] = {1, 1, -1, 1, -1, -1, 1, -1};
    const double re[8] = {2, 1, -2, 1, -2, -1, 2, -1};
    assert_double_equal(dist(ELSA_PROCRUSTES_RIEMANNIAN, 0, 4, 2, sq, re), atan(1.0 / 3), 1e-15);
    assert_double_equal(dist(ELSA_PROCRUSTES_FULL, 0, 4, 2, sq, re), 1 / sqrt(10.0), 1e-15);
    assert_double_equal(dist(ELSA_PROCRUSTES_PARTIAL, 0, 4, 2, sq, re), 2 * sin(atan(1.0 / 3) / 2),
                        1e-15);
    assert_double_equal(dist(ELSA_PROCRUSTES_SIZE_AND_SHAPE, 0, 4, 2, sq, re), 2.0, 1e-14);
    assert_double_equal(dist(ELSA_PROCRUSTES_RMS, 0, 4, 2, sq, re), 1.0, 1e-14);
    /* 3D: +-(3,0,0), +-(0,2,0), +-(0,0,1) against its mirror in x: X^T X =
     * diag(18, 8, 2) and Z^T W = diag(-18, 8, 2) / 28, det < 0: the smallest
     * singular value is negated, cos rho = (18 + 8 - 2) / 28 = 6/7; with
     * reflections the distance is 0. */
    const double oc[18] = {3, 0, 0, -3, 0, 0, 0, 2, 0, 0, -2, 0, 0, 0, 1, 0, 0, -1};
    double mi[18];
    memcpy(mi, oc, sizeof mi);
    for (int p = 0; p < 6; p++)
        mi[3 * p] = -mi[3 * p];
    assert_double_equal(dist(ELSA_PROCRUSTES_RIEMANNIAN, 0, 6, 3, oc, mi), acos(6.0 / 7), 1e-15);
    assert_double_equal(dist(ELSA_PROCRUSTES_RIEMANNIAN, 1, 6, 3, oc, mi), 0.0, 1e-15);
    /* d_S^2 = 28 + 28 - 2 * 28 * 6/7 = 8 */
    assert_double_equal(dist(ELSA_PROCRUSTES_SIZE_AND_SHAPE, 0, 6, 3, oc, mi), sqrt(8.0), 1e-14);
    /* centroid size and pre-shape */
    assert_double_equal(elsa_procrustes_centroid_size(6, 3, oc), sqrt(28.0), 1e-15);
    double Z[18];
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_procrustes_preshape(ctx, 6, 3, oc, Z), 0);
    assert_double_equal(elsa_procrustes_centroid_size(6, 3, Z), 1.0, 1e-15);
    assert_double_equal(Z[0], 3 / sqrt(28.0), 1e-15);
    elsa_context_free(&ctx);
}

/* R shapes Helmertizes; elsa centres.  (H X)^T (H Y) = X_c^T Y_c. */
static void test_helmert(void **state)
{
    (void)state;
    enum { K = 9 };
    double H[(K - 1) * K] = {0}, X[K * 3], Y[K * 3];
    for (int j = 1; j < K; j++) { /* R's defh: row j-1 */
        for (int c = 0; c < j; c++)
            H[(j - 1) * K + c] = -1 / sqrt((double)j * (j + 1));
        H[(j - 1) * K + j] = j / sqrt((double)j * (j + 1));
    }
    uint64_t st = 3;
    random_config(K, 3, X, &st);
    random_config(K, 3, Y, &st);
    double cx[3] = {0}, cy[3] = {0};
    for (int p = 0; p < K; p++)
        for (int a = 0; a < 3; a++) {
            cx[a] += X[p * 3 + a] / K;
            cy[a] += Y[p * 3 + a] / K;
        }
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double h = 0, c = 0;
            for (int r = 0; r < K - 1; r++) {
                double hx = 0, hy = 0;
                for (int p = 0; p < K; p++) {
                    hx += H[r * K + p] * X[p * 3 + a];
                    hy += H[r * K + p] * Y[p * 3 + b];
                }
                h += hx * hy;
            }
            for (int p = 0; p < K; p++)
                c += (X[p * 3 + a] - cx[a]) * (Y[p * 3 + b] - cy[b]);
            assert_double_equal(h, c, 1e-13);
        }
}

static void test_opa(void **state)
{
    (void)state;
    uint64_t st = 17;
    const int32_t k = 25;
    double A[25 * 3], B[25 * 3], R[9], t[3] = {-1, 2, 30}, Bh[25 * 3], Ah[25 * 3];
    random_config(k, 3, A, &st);
    rotation(3, 0.4, 1.1, -2.0, R);
    similarity(k, 3, A, 2.5, R, t, B);
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_opa_result o;
    assert_int_equal(elsa_procrustes_opa(ctx, k, 3, A, B, 1, 0, &o, Ah, Bh), 0);
    /* B = 2.5 A R + t is fitted back by R^T and 1 / 2.5 */
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            assert_double_equal(o.R[a * 3 + b], R[b * 3 + a], 1e-13);
    assert_double_equal(o.s, 0.4, 1e-14);
    assert_true(o.OSS < 1e-24 && o.rmsd < 1e-12 && o.rho < 1e-12);
    for (int i = 0; i < k * 3; i++)
        assert_double_equal(Bh[i], Ah[i], 1e-12);
    /* without scaling the residual is the size difference */
    assert_int_equal(elsa_procrustes_opa(ctx, k, 3, A, B, 0, 0, &o, NULL, NULL), 0);
    double S = elsa_procrustes_centroid_size(k, 3, A);
    assert_double_equal(sqrt(o.OSS), 1.5 * S, 1e-12);
    assert_double_equal(o.rmsd, dist(ELSA_PROCRUSTES_RMS, 0, k, 3, A, B), 1e-12);
    /* a mirrored B: reflect finds an orthogonal R with det -1 */
    for (int p = 0; p < k; p++)
        B[p * 3 + 2] = -B[p * 3 + 2];
    assert_int_equal(elsa_procrustes_opa(ctx, k, 3, A, B, 1, 1, &o, NULL, NULL), 0);
    double det = o.R[0] * (o.R[4] * o.R[8] - o.R[5] * o.R[7]) -
                 o.R[1] * (o.R[3] * o.R[8] - o.R[5] * o.R[6]) +
                 o.R[2] * (o.R[3] * o.R[7] - o.R[4] * o.R[6]);
    assert_double_equal(det, -1.0, 1e-12);
    assert_true(o.OSS < 1e-22);
    assert_int_equal(elsa_procrustes_opa(ctx, k, 3, A, B, 1, 0, &o, NULL, NULL), 0);
    assert_true(o.OSS > 1e-3);
    elsa_context_free(&ctx);
}

/* n noisy similarity copies of a known mean: GPA recovers it. */
static double *copies(const double *mu, int64_t n, int32_t k, double noise, double mode_amp,
                      uint64_t seed)
{
    uint64_t st = seed;
    double *X = malloc((size_t)(n * k * 3) * sizeof *X), *Y = malloc((size_t)k * 3 * sizeof *Y);
    for (int64_t i = 0; i < n; i++) {
        double R[9],
            t[3] = {10 * elsa_splitmix64_uniform(&st), -3, 5 * elsa_splitmix64_uniform(&st)};
        rotation(3, 6.28 * elsa_splitmix64_uniform(&st), 3 * elsa_splitmix64_uniform(&st),
                 6.28 * elsa_splitmix64_uniform(&st), R);
        double amp = mode_amp * (i % 2 ? 1.0 : -1.0) * (0.5 + 0.5 * (double)(i / 2 % 3) / 2);
        for (int32_t p = 0; p < k; p++)
            for (int a = 0; a < 3; a++)
                Y[p * 3 + a] = mu[p * 3 + a] + noise * (2 * elsa_splitmix64_uniform(&st) - 1) +
                               (a == 1 ? amp * mu[p * 3] : 0.0); /* a shear mode */
        similarity(k, 3, Y, 0.5 + elsa_splitmix64_uniform(&st), R, t, X + i * k * 3);
    }
    free(Y);
    return X;
}

static elsa_procrustes_gpa *gpa_of(const double *X, int64_t n, int32_t k,
                                   const elsa_procrustes_gpa_options *o, elsa_procrustes_set **ps)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_set *s = NULL;
    assert_int_equal(elsa_procrustes_set_alloc(ctx, n, k, 3, &s), 0);
    for (int64_t i = 0; i < n; i++)
        assert_int_equal(elsa_procrustes_set_put(ctx, s, i, X + i * k * 3), 0);
    elsa_procrustes_gpa *g = NULL;
    int rc = elsa_procrustes_gpa_run(ctx, s, o, &g);
    if (rc)
        print_message("%s\n", elsa_context_message(ctx));
    assert_int_equal(rc, 0);
    elsa_context_free(&ctx);
    if (ps)
        *ps = s;
    else
        elsa_procrustes_set_free(&s);
    return g;
}

static void test_gpa_recovers_mean(void **state)
{
    (void)state;
    const int32_t k = 30;
    const int64_t n = 24;
    double mu[30 * 3];
    uint64_t st = 2385;
    random_config(k, 3, mu, &st);
    /* exact copies: the mean is mu's shape, rho = 0 */
    double *X = copies(mu, n, k, 0.0, 0.0, 1);
    elsa_procrustes_set *s = NULL;
    elsa_procrustes_gpa_options tight = elsa_procrustes_gpa_options_default();
    tight.tol1 = tight.tol2 = 1e-13;
    elsa_procrustes_gpa *g = gpa_of(X, n, k, &tight, &s);
    print_message("exact copies: rho(mean, truth) %.3g, rmsrho %.3g, %d sweeps, %d rounds\n",
                  dist(ELSA_PROCRUSTES_RIEMANNIAN, 0, k, 3, g->mean, mu), g->rmsrho, g->sweeps,
                  g->rounds);
    assert_true(dist(ELSA_PROCRUSTES_RIEMANNIAN, 0, k, 3, g->mean, mu) < 1e-10);
    assert_true(g->rmsrho < 1e-10);
    /* every fitted configuration is the mean (to the angle sqrt(tol) that the
     * objective-decrease criterion leaves) */
    double F[30 * 3];
    for (int64_t i = 0; i < n; i++) {
        elsa_procrustes_gpa_fitted(g, s, i, F);
        for (int q = 0; q < k * 3; q++)
            assert_double_equal(F[q], g->mean[q], 1e-5 * elsa_procrustes_centroid_size(k, 3, mu));
    }
    elsa_procrustes_gpa_free(&g);
    elsa_procrustes_set_free(&s);
    free(X);
    /* noise 0.01: the mean is within the noise */
    X = copies(mu, n, k, 0.01, 0.0, 2);
    elsa_procrustes_gpa_options o = elsa_procrustes_gpa_options_default();
    o.n_modes = 2;
    g = gpa_of(X, n, k, &o, NULL);
    double r = dist(ELSA_PROCRUSTES_RIEMANNIAN, 0, k, 3, g->mean, mu);
    print_message("noisy copies: rho(mean, truth) %.3g, rmsrho %.3g, %d sweeps, %d rounds\n", r,
                  g->rmsrho, g->sweeps, g->rounds);
    assert_true(r < 2 * g->rmsrho / sqrt((double)n)); /* the noise of a mean of n */
    assert_true(g->converged);
    elsa_procrustes_gpa_free(&g);
    free(X);
    /* one shear mode of variation and little noise: one dominant component */
    X = copies(mu, n, k, 0.002, 0.3, 3);
    g = gpa_of(X, n, k, &o, NULL);
    print_message("one mode: percent %.2f %.2f\n", g->percent[0], g->percent[1]);
    assert_true(g->percent[0] > 95);
    /* loadings are unit vectors, orthogonal */
    double n0 = 0, n1 = 0, d01 = 0;
    for (int q = 0; q < k * 3; q++) {
        n0 += g->loadings[q] * g->loadings[q];
        n1 += g->loadings[k * 3 + q] * g->loadings[k * 3 + q];
        d01 += g->loadings[q] * g->loadings[k * 3 + q];
    }
    assert_double_equal(n0, 1.0, 1e-10);
    assert_double_equal(n1, 1.0, 1e-10);
    assert_true(fabs(d01) < 1e-10);
    /* the scores carry the variance: sum of squares / (n - 1) = sdev^2 */
    double ss = 0;
    for (int64_t i = 0; i < n; i++)
        ss += g->scores[i * g->n_pc] * g->scores[i * g->n_pc];
    assert_double_equal(ss / (n - 1), g->sdev[0] * g->sdev[0], 1e-12);
    /* invariance: moving the inputs by similarities changes no shape result */
    double *X2 = malloc((size_t)(n * k * 3) * sizeof *X2), R[9], t[3] = {4, 5, 6};
    rotation(3, 1.0, 2.0, 3.0, R);
    for (int64_t i = 0; i < n; i++)
        similarity(k, 3, X + i * k * 3, 1.0 + 0.1 * (double)i, R, t, X2 + i * k * 3);
    elsa_procrustes_gpa *g2 = gpa_of(X2, n, k, &o, NULL);
    assert_double_equal(g2->rmsrho, g->rmsrho, 1e-6);
    assert_double_equal(g2->percent[0], g->percent[0], 1e-4);
    assert_true(dist(ELSA_PROCRUSTES_RIEMANNIAN, 0, k, 3, g->mean, g2->mean) < 1e-5);
    elsa_procrustes_gpa_free(&g2);
    elsa_procrustes_gpa_free(&g);
    /* partial tangent: unit-size mean */
    o.tangent = ELSA_PROCRUSTES_TANGENT_PARTIAL;
    g = gpa_of(X, n, k, &o, NULL);
    assert_double_equal(elsa_procrustes_centroid_size(k, 3, g->mean), 1.0, 1e-12);
    elsa_procrustes_gpa_free(&g);
    elsa_procrustes_gpa_free(&g);
    free(X2);
    free(X);
}

static void test_errors(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_set *s = NULL;
    assert_int_equal(elsa_procrustes_set_alloc(ctx, 0, 10, 3, &s), ELSA_EUSAGE);
    assert_int_equal(elsa_procrustes_set_alloc(ctx, 3, 1, 3, &s), ELSA_EUSAGE);
    assert_int_equal(elsa_procrustes_set_alloc(ctx, 3, 10, 4, &s), ELSA_EUSAGE);
    assert_null(s);
    assert_int_equal(elsa_procrustes_set_alloc(ctx, 2, 4, 2, &s), 0);
    double X[8] = {0, 0, 1, 0, 1, 1, 0, 1}, P[8] = {2, 2, 2, 2, 2, 2, 2, 2};
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 2, X), ELSA_EUSAGE);
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 0, P), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "centroid size 0"));
    double bad[8] = {0, 0, 1, NAN, 1, 1, 0, 1};
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 0, bad), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "landmark 1"));
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 0, X), 0);
    double D[4];
    elsa_procrustes_gpa *g = NULL;
    /* row 1 missing */
    assert_int_equal(elsa_procrustes_distance_matrix(ctx, s, ELSA_PROCRUSTES_FULL, 0, D),
                     ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "row 1"));
    assert_int_equal(elsa_procrustes_gpa_run(ctx, s, NULL, &g), ELSA_EUSAGE);
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 1, X), 0);
    assert_int_equal(elsa_procrustes_distance_matrix(ctx, s, (elsa_procrustes_type)9, 0, D),
                     ELSA_EUSAGE);
    elsa_procrustes_gpa_options o = elsa_procrustes_gpa_options_default();
    o.tol1 = -1;
    assert_int_equal(elsa_procrustes_gpa_run(ctx, s, &o, &g), ELSA_EUSAGE);
    assert_null(g);
    elsa_procrustes_set_free(&s);
    /* one shape is no GPA */
    assert_int_equal(elsa_procrustes_set_alloc(ctx, 1, 4, 2, &s), 0);
    assert_int_equal(elsa_procrustes_set_put(ctx, s, 0, X), 0);
    assert_int_equal(elsa_procrustes_gpa_run(ctx, s, NULL, &g), ELSA_EINPUT);
    elsa_procrustes_set_free(&s);
    /* pairwise functions */
    double d;
    assert_int_equal(elsa_procrustes_distance(ctx, ELSA_PROCRUSTES_FULL, 0, 4, 2, X, P, &d),
                     ELSA_EINPUT);
    assert_int_equal(elsa_procrustes_distance(ctx, ELSA_PROCRUSTES_FULL, 0, 1, 2, X, X, &d),
                     ELSA_EUSAGE);
    assert_int_equal(elsa_procrustes_distance(ctx, (elsa_procrustes_type)-1, 0, 4, 2, X, X, &d),
                     ELSA_EUSAGE);
    assert_int_equal(elsa_procrustes_distance(ctx, ELSA_PROCRUSTES_FULL, 0, 4, 2, X, bad, &d),
                     ELSA_EINPUT);
    elsa_procrustes_opa_result r;
    assert_int_equal(elsa_procrustes_opa(ctx, 4, 2, X, P, 1, 0, &r, NULL, NULL), ELSA_EINPUT);
    assert_int_equal(elsa_procrustes_opa(ctx, 4, 5, X, X, 1, 0, &r, NULL, NULL), ELSA_EUSAGE);
    double Z[8];
    assert_int_equal(elsa_procrustes_preshape(ctx, 4, 2, P, Z), ELSA_EINPUT);
    /* type names */
    assert_int_equal(elsa_procrustes_type_parse("size-and-shape"), ELSA_PROCRUSTES_SIZE_AND_SHAPE);
    assert_int_equal(elsa_procrustes_type_parse("Riemannian"), ELSA_PROCRUSTES_RIEMANNIAN);
    assert_int_equal(elsa_procrustes_type_parse("euclid"), -1);
    assert_string_equal(elsa_procrustes_type_name(ELSA_PROCRUSTES_RMS), "rms");
    elsa_context_free(&ctx);
}

/* max_sweeps reached: ELSA_ENUMERIC with the last iterate returned. */
static void test_not_converged(void **state)
{
    (void)state;
    double mu[20 * 3];
    uint64_t st = 8;
    random_config(20, 3, mu, &st);
    double *X = copies(mu, 10, 20, 0.2, 0.0, 4);
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_set *s = NULL;
    assert_int_equal(elsa_procrustes_set_alloc(ctx, 10, 20, 3, &s), 0);
    for (int i = 0; i < 10; i++)
        assert_int_equal(elsa_procrustes_set_put(ctx, s, i, X + i * 60), 0);
    elsa_procrustes_gpa_options o = elsa_procrustes_gpa_options_default();
    o.max_sweeps = 1;
    o.tol1 = o.tol2 = 0;
    elsa_procrustes_gpa *g = NULL;
    assert_int_equal(elsa_procrustes_gpa_run(ctx, s, &o, &g), ELSA_ENUMERIC);
    assert_non_null(g);
    assert_false(g->converged);
    assert_non_null(strstr(elsa_context_message(ctx), "did not converge"));
    assert_true(isfinite(g->rmsrho));
    elsa_procrustes_gpa_free(&g);
    elsa_procrustes_set_free(&s);
    elsa_context_free(&ctx);
    free(X);
}

/* Every allocation may fail: no crash, no leak, ELSA_ENOMEM. */
static void test_allocation_failures(void **state)
{
    (void)state;
    double mu[12 * 3];
    uint64_t st = 21;
    random_config(12, 3, mu, &st);
    double *X = copies(mu, 6, 12, 0.05, 0.2, 9);
    for (long fail_at = 1;; fail_at++) {
        elsa_context *ctx = elsa_context_alloc();
        elsa_context_fail_allocation(ctx, fail_at, 1);
        elsa_procrustes_set *s = NULL;
        elsa_procrustes_gpa *g = NULL;
        double D[36];
        elsa_procrustes_gpa_options o = elsa_procrustes_gpa_options_default();
        o.n_modes = 3;
        int rc = elsa_procrustes_set_alloc(ctx, 6, 12, 3, &s);
        for (int i = 0; i < 6 && !rc; i++)
            rc = elsa_procrustes_set_put(ctx, s, i, X + i * 36);
        if (!rc)
            rc = elsa_procrustes_distance_matrix(ctx, s, ELSA_PROCRUSTES_FULL, 0, D);
        if (!rc)
            rc = elsa_procrustes_gpa_run(ctx, s, &o, &g);
        long made = elsa_context_fail_allocation(ctx, 0, 0);
        elsa_procrustes_gpa_free(&g);
        elsa_procrustes_set_free(&s);
        elsa_context_free(&ctx);
        if (rc == 0) {
            assert_true(fail_at > 5);
            break;
        }
        assert_int_equal(rc, ELSA_ENOMEM);
        (void)made;
        assert_true(fail_at < 200);
    }
    free(X);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_invariance),
        cmocka_unit_test(test_identical),
        cmocka_unit_test(test_triangle),
        cmocka_unit_test(test_closed_forms),
        cmocka_unit_test(test_helmert),
        cmocka_unit_test(test_opa),
        cmocka_unit_test(test_gpa_recovers_mean),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_not_converged),
        cmocka_unit_test(test_allocation_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
