/* lib/stats: PCA from known modes, against dense LAPACK, Gram against
 * covariance, scores, distances, scale-normalising, leave-one-out,
 * specificity, means, the bending regression, expression differences on
 * synthetic faces, validity, and every bad-input path of the library. */
#include "testutil.h"

#include <hdf5.h>

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth.h"

static uint64_t seed_state = 7;
static double urand(void) { return elsa_splitmix64_uniform(&seed_state); }

/* Orthonormal columns Q (m x k) by Gram-Schmidt of random vectors. */
static void orthonormal(int64_t m, int k, double *Q)
{
    for (int j = 0; j < k; j++) {
        for (int64_t i = 0; i < m; i++)
            Q[i * k + j] = urand() - 0.5;
        for (int pass = 0; pass < 2; pass++)
            for (int c = 0; c < j; c++) {
                double d = 0;
                for (int64_t i = 0; i < m; i++)
                    d += Q[i * k + j] * Q[i * k + c];
                for (int64_t i = 0; i < m; i++)
                    Q[i * k + j] -= d * Q[i * k + c];
            }
        double nn = 0;
        for (int64_t i = 0; i < m; i++)
            nn += Q[i * k + j] * Q[i * k + j];
        for (int64_t i = 0; i < m; i++)
            Q[i * k + j] /= sqrt(nn);
    }
}

/* X (n x E) = 1 m^T + S Phi with Phi (k x E) orthonormal rows and S (n x k)
 * centred orthogonal columns of squared norm (n - 1) var_j. */
static void known_data(int64_t n, int32_t E, int k, const double *var, double *X, double *Phi,
                       double *mean)
{
    double *Q = malloc(sizeof(double) * (size_t)E * (size_t)k);
    double *S = malloc(sizeof(double) * (size_t)(n + 1) * (size_t)(k + 1));
    orthonormal(E, k, Q);
    for (int j = 0; j < k; j++)
        for (int32_t e = 0; e < E; e++)
            Phi[(int64_t)j * E + e] = Q[(int64_t)e * k + j];
    /* centred orthonormal columns: orthonormal in R^n against the ones vector */
    double *T = malloc(sizeof(double) * (size_t)n * (size_t)(k + 1));
    for (int j = 0; j <= k; j++)
        for (int64_t i = 0; i < n; i++)
            T[i * (k + 1) + j] = j == 0 ? 1.0 : urand() - 0.5;
    for (int j = 0; j <= k; j++) {
        for (int pass = 0; pass < 2; pass++)
            for (int c = 0; c < j; c++) {
                double d = 0;
                for (int64_t i = 0; i < n; i++)
                    d += T[i * (k + 1) + j] * T[i * (k + 1) + c];
                for (int64_t i = 0; i < n; i++)
                    T[i * (k + 1) + j] -= d * T[i * (k + 1) + c];
            }
        double nn = 0;
        for (int64_t i = 0; i < n; i++)
            nn += T[i * (k + 1) + j] * T[i * (k + 1) + j];
        for (int64_t i = 0; i < n; i++)
            T[i * (k + 1) + j] /= sqrt(nn);
    }
    for (int32_t e = 0; e < E; e++)
        mean[e] = 2.385 + 0.7 * urand();
    for (int64_t i = 0; i < n; i++)
        for (int32_t e = 0; e < E; e++) {
            double x = mean[e];
            for (int j = 0; j < k; j++)
                x += T[i * (k + 1) + j + 1] * sqrt((double)(n - 1) * var[j]) *
                     Phi[(int64_t)j * E + e];
            X[i * E + e] = x;
        }
    free(Q);
    free(S);
    free(T);
}

static double dot(int32_t E, const double *a, const double *b)
{
    double s = 0;
    for (int32_t e = 0; e < E; e++)
        s += a[e] * b[e];
    return s;
}

static void check_known(int method)
{
    const int64_t n = 14;
    const int32_t E = 60;
    const int k = 4;
    const double var[4] = {0.0312, 0.0107, 0.00281, 0.000473};
    double *X = malloc(sizeof(double) * (size_t)(n * E)), *Phi = malloc(sizeof(double) * 4 * E);
    double mean[60];
    known_data(n, E, k, var, X, Phi, mean);
    elsa_context *ctx = elsa_context_alloc();
    elsa_stats_data *d = NULL;
    assert_int_equal(elsa_stats_data_from_matrix(ctx, n, E, X, NULL, &d), ELSA_OK);
    elsa_stats_pca_options o = elsa_stats_pca_options_default();
    o.method = method;
    elsa_stats_pca *p = NULL;
    assert_int_equal(elsa_stats_pca_data(ctx, d, &o, &p), ELSA_OK);
    /* automatic k: exactly the 4 modes of non-zero variance */
    assert_int_equal(p->k, 4);
    for (int j = 0; j < k; j++) {
        assert_double_equal(p->variances[j] / var[j], 1.0, 1e-10);
        assert_double_equal(fabs(dot(E, p->modes + j * E, Phi + j * E)), 1.0, 1e-10);
        for (int c = 0; c < k; c++)
            assert_double_equal(dot(E, p->modes + j * E, p->modes + c * E), c == j, 1e-12);
        /* sign: the largest entry positive */
        double big = 0;
        for (int32_t e = 0; e < E; e++)
            if (fabs(p->modes[j * E + e]) > fabs(big))
                big = p->modes[j * E + e];
        assert_true(big > 0);
    }
    assert_double_equal(p->cumulative[k - 1], 1.0, 1e-10);
    assert_double_equal(p->total_variance, var[0] + var[1] + var[2] + var[3], 1e-12);
    for (int32_t e = 0; e < E; e++)
        assert_double_equal(p->mean[e], mean[e], 1e-12);
    /* scores reconstruct the rows */
    double L[60], sc[4], res;
    for (int64_t i = 0; i < n; i++) {
        elsa_stats_pca_shape(p, k, p->scores + i * k, L, NULL);
        for (int32_t e = 0; e < E; e++)
            assert_double_equal(L[e], X[i * E + e], 1e-12);
        elsa_stats_pca_project(p, X + i * E, k, sc, &res);
        for (int j = 0; j < k; j++)
            assert_double_equal(sc[j], p->scores[i * k + j], 1e-12);
        assert_true(res < 1e-7);
    }
    /* an asked-for mode beyond the rank is refused; beyond n - 1 is usage */
    o.modes = 5;
    elsa_stats_pca *q = NULL;
    assert_int_equal(elsa_stats_pca_data(ctx, d, &o, &q), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "span only 4"));
    o.modes = (int32_t)n;
    assert_int_equal(elsa_stats_pca_data(ctx, d, &o, &q), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "at most 13 modes"));
    assert_null(q);
    elsa_stats_pca_free(&p);
    elsa_stats_data_free(&d);
    elsa_context_free(&ctx);
    free(X);
    free(Phi);
}

static void test_known_modes_gram(void **state)
{
    (void)state;
    check_known(ELSA_STATS_PCA_GRAM);
}

static void test_known_modes_covariance(void **state)
{
    (void)state;
    check_known(ELSA_STATS_PCA_COVARIANCE);
}

/* Random data: PCA against LAPACK dsyev on the dense covariance, and the two
 * paths against each other; small stripes so several stripes are used.  The
 * Gram matrix of the first 1, 2, 3, 8, 9 rows (the two workers split rows
 * and blocks; with few rows some parts are empty) against the plain sum. */
static void test_dense_and_paths(void **state)
{
    (void)state;
    const int64_t n = 9;
    const int32_t E = 700;
    double *X = malloc(sizeof(double) * (size_t)(n * E));
    for (int64_t i = 0; i < n * E; i++)
        X[i] = 1.5 + urand() * (1 + 0.3 * (double)(i % 7));
    double *C = calloc((size_t)E * E, sizeof(double)), *mean = calloc((size_t)E, sizeof(double));
    for (int64_t i = 0; i < n; i++)
        for (int32_t e = 0; e < E; e++)
            mean[e] += X[i * E + e] / (double)n;
    double *Y = malloc(sizeof(double) * (size_t)(n * E));
    for (int64_t i = 0; i < n * E; i++)
        Y[i] = X[i] - mean[i % E];
    cblas_dgemm(CblasRowMajor, CblasTrans, CblasNoTrans, E, E, (int)n, 1.0 / (double)(n - 1), Y,
                E, Y, E, 0.0, C, E);
    double *w = malloc(sizeof(double) * (size_t)E);
    assert_int_equal(LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'L', E, C, E, w), 0);
    elsa_context *ctx = elsa_context_alloc();
    elsa_stats_data_options dopt = elsa_stats_data_options_default();
    dopt.stripe_bytes = 8 * n * 256; /* 256-column stripes: 3 stripes */
    elsa_stats_data *d = NULL;
    assert_int_equal(elsa_stats_data_from_matrix(ctx, n, E, X, &dopt, &d), ELSA_OK);
    assert_int_equal(elsa_stats_data_stripe_width(d), 256);
    elsa_stats_pca_options o = elsa_stats_pca_options_default();
    o.modes = 5;
    o.method = ELSA_STATS_PCA_GRAM;
    elsa_stats_pca *g = NULL, *c = NULL;
    assert_int_equal(elsa_stats_pca_data(ctx, d, &o, &g), ELSA_OK);
    o.method = ELSA_STATS_PCA_COVARIANCE;
    assert_int_equal(elsa_stats_pca_data(ctx, d, &o, &c), ELSA_OK);
    for (int32_t e = 0; e < E; e++)
        assert_double_equal(g->mean[e], mean[e], 1e-13);
    double tr = 0;
    for (int32_t e = 0; e < E; e++)
        tr += w[e];
    assert_double_equal(g->total_variance / tr, 1.0, 1e-12);
    assert_double_equal(c->total_variance / tr, 1.0, 1e-12);
    for (int j = 0; j < 5; j++) {
        double lam = w[E - 1 - j];
        assert_double_equal(g->variances[j] / lam, 1.0, 1e-10);
        assert_double_equal(c->variances[j] / lam, 1.0, 1e-10);
        double dd = 0, dg = 0;
        for (int32_t e = 0; e < E; e++) {
            dd += g->modes[j * E + e] * C[(int64_t)e * E + (E - 1 - j)];
            dg += g->modes[j * E + e] * c->modes[j * E + e];
        }
        assert_double_equal(fabs(dd), 1.0, 1e-9);
        assert_double_equal(dg, 1.0, 1e-9); /* same sign convention */
        for (int64_t i = 0; i < n; i++)
            assert_double_equal(g->scores[i * 5 + j], c->scores[i * 5 + j], 1e-9);
    }
    elsa_stats_pca_free(&g);
    elsa_stats_pca_free(&c);
    elsa_stats_data_free(&d);
    const int64_t sizes[5] = {1, 2, 3, 8, 9};
    double G[81];
    for (int q = 0; q < 5; q++) {
        const int64_t m = sizes[q];
        assert_int_equal(elsa_stats_data_from_matrix(ctx, m, E, X, &dopt, &d), ELSA_OK);
        assert_int_equal(elsa_stats_data_gram(ctx, d, G, NULL), ELSA_OK);
        const double *mu = elsa_stats_data_mean(d);
        for (int64_t i = 0; i < m; i++)
            for (int64_t j = 0; j < m; j++) {
                double want = 0, big = 0;
                for (int32_t e = 0; e < E; e++) {
                    double a = X[i * E + e] - mu[e], b = X[j * E + e] - mu[e];
                    want += a * b;
                    big += fabs(a * b);
                }
                assert_double_equal(G[i * m + j], want, 1e-13 * big + 1e-300);
            }
        elsa_stats_data_free(&d);
    }
    elsa_context_free(&ctx);
    free(X);
    free(C);
    free(mean);
    free(Y);
    free(w);
}

/* Distances by the Gram trick against brute force; scale-normalising. */
static void test_distances(void **state)
{
    (void)state;
    const int64_t n = 11;
    const int32_t E = 300;
    double *X = malloc(sizeof(double) * (size_t)(n * E));
    for (int64_t i = 0; i < n * E; i++)
        X[i] = 2.0 + urand();
    memcpy(X + 5 * E, X + 2 * E, sizeof(double) * E); /* rows 2 and 5 equal */
    for (int32_t e = 0; e < E; e++)                    /* row 7 = 3.5 x row 1 */
        X[7 * E + e] = 3.5 * X[1 * E + e];
    elsa_context *ctx = elsa_context_alloc();
    for (int sn = 0; sn < 2; sn++) {
        elsa_stats_data_options o = elsa_stats_data_options_default();
        o.scale_normalise = sn;
        o.stripe_bytes = 8 * n * 256;
        elsa_stats_data *d = NULL;
        assert_int_equal(elsa_stats_data_from_matrix(ctx, n, E, X, &o, &d), ELSA_OK);
        double *D = malloc(sizeof(double) * (size_t)(n * n));
        int64_t refined = 0;
        assert_int_equal(elsa_stats_distance_matrix(ctx, d, NULL, D, &refined), ELSA_OK);
        assert_true(refined >= 1);
        for (int64_t i = 0; i < n; i++) {
            double si = 0, sj;
            for (int32_t e = 0; e < E; e++)
                si += X[i * E + e];
            for (int64_t j = 0; j < n; j++) {
                sj = 0;
                for (int32_t e = 0; e < E; e++)
                    sj += X[j * E + e];
                double fi = sn ? 1 / si : 1, fj = sn ? 1 / sj : 1, d2 = 0;
                for (int32_t e = 0; e < E; e++)
                    d2 += (X[i * E + e] * fi - X[j * E + e] * fj) *
                          (X[i * E + e] * fi - X[j * E + e] * fj);
                assert_double_equal(D[i * n + j], sqrt(d2), 1e-12 * (1 + sqrt(d2)));
                assert_double_equal(D[i * n + j], D[j * n + i], 0);
            }
        }
        assert_true(D[2 * n + 5] == 0.0);
        if (sn) {
            assert_true(D[1 * n + 7] < 1e-15); /* equal after normalising */
            const double *sc = elsa_stats_data_scale(d);
            double row[300], s = 0;
            assert_int_equal(elsa_stats_data_read_rows(ctx, d, 3, 1, row), ELSA_OK);
            for (int32_t e = 0; e < E; e++)
                s += row[e];
            assert_double_equal(s, 1.0, 1e-13);
            assert_true(sc[3] > 600);
        }
        int64_t idx[22];
        double dist[22];
        assert_int_equal(elsa_stats_nearest(ctx, n, D, 2, idx, dist), ELSA_OK);
        assert_int_equal(idx[2 * 2], 5);
        assert_true(dist[0] <= dist[1]);
        assert_int_equal(elsa_stats_nearest(ctx, n, D, (int32_t)n, idx, dist), ELSA_EUSAGE);
        free(D);
        elsa_stats_data_free(&d);
    }
    /* a non-positive length */
    X[3 * E + 17] = -0.5;
    elsa_stats_data *d = NULL;
    assert_int_equal(elsa_stats_data_from_matrix(ctx, n, E, X, NULL, &d), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "row 3: edge 17"));
    /* NaN and infinity, later in a row than a good value */
    const double odd[2] = {NAN, INFINITY};
    for (int k = 0; k < 2; k++) {
        X[3 * E + 17] = 1.0;
        X[4 * E + E - 1] = odd[k];
        assert_int_equal(elsa_stats_data_from_matrix(ctx, n, E, X, NULL, &d), ELSA_EINPUT);
        assert_non_null(strstr(elsa_context_message(ctx), "edge"));
        char want[64];
        snprintf(want, sizeof want, "row 4: edge %d has length %s", E - 1, k ? "inf" : "nan");
        assert_non_null(strstr(elsa_context_message(ctx), want));
    }
    elsa_context_free(&ctx);
    free(X);
}

/* Leave-one-out by the Gram trick against refitting without each row;
 * specificity deterministic and sane. */
static void test_quality(void **state)
{
    (void)state;
    const int64_t n = 8;
    const int32_t E = 50;
    double *X = malloc(sizeof(double) * (size_t)(n * E));
    for (int64_t i = 0; i < n * E; i++)
        X[i] = 1.0 + urand() * (1 + (double)(i % 5));
    elsa_context *ctx = elsa_context_alloc();
    elsa_stats_data *d = NULL;
    assert_int_equal(elsa_stats_data_from_matrix(ctx, n, E, X, NULL, &d), ELSA_OK);
    elsa_stats_pca *p = NULL;
    assert_int_equal(elsa_stats_pca_data(ctx, d, NULL, &p), ELSA_OK);
    assert_int_equal(p->k, 7);
    const int32_t K = 5;
    double gm[5], gs[5], want[5] = {0};
    assert_int_equal(elsa_stats_generalisation(ctx, p, K, gm, gs), ELSA_OK);
    double *Xo = malloc(sizeof(double) * (size_t)((n - 1) * E));
    for (int64_t i = 0; i < n; i++) {
        for (int64_t a = 0, r = 0; a < n; a++)
            if (a != i)
                memcpy(Xo + (r++) * E, X + a * E, sizeof(double) * E);
        elsa_stats_data *dd = NULL;
        elsa_stats_pca *q = NULL;
        elsa_stats_pca_options o = elsa_stats_pca_options_default();
        o.modes = K;
        assert_int_equal(elsa_stats_data_from_matrix(ctx, n - 1, E, Xo, NULL, &dd), ELSA_OK);
        assert_int_equal(elsa_stats_pca_data(ctx, dd, &o, &q), ELSA_OK);
        double sc[5], res;
        for (int32_t k = 1; k <= K; k++) {
            elsa_stats_pca_project(q, X + i * E, k, sc, &res);
            want[k - 1] += res / (double)n;
        }
        elsa_stats_pca_free(&q);
        elsa_stats_data_free(&dd);
    }
    for (int32_t k = 0; k < K; k++) {
        assert_double_equal(gm[k], want[k], 1e-9 * want[k]);
        if (k)
            assert_true(gm[k] <= gm[k - 1] + 1e-12);
    }
    double s1[5], s2[5];
    assert_int_equal(elsa_stats_specificity(ctx, p, K, 200, 42, s1, NULL), ELSA_OK);
    assert_int_equal(elsa_stats_specificity(ctx, p, K, 200, 42, s2, NULL), ELSA_OK);
    for (int32_t k = 0; k < K; k++) {
        assert_true(s1[k] == s2[k] && s1[k] > 0);
    }
    /* bad ranges */
    assert_int_equal(elsa_stats_generalisation(ctx, p, 7, gm, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_stats_specificity(ctx, p, 8, 10, 1, s1, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_stats_specificity(ctx, p, 2, 0, 1, s1, NULL), ELSA_EUSAGE);
    elsa_stats_pca_free(&p);
    elsa_stats_data_free(&d);
    elsa_context_free(&ctx);
    free(X);
    free(Xo);
}

/* ---- stores ------------------------------------------------------------ */

static char dir[512];

/* A store of n jittered grids, labels group = a|b alternating (lengths
 * deflated at level deflate, 0 none). */
static void grid_store_chunked(const char *path, int n, int nx, int deflate, int chunk_rows)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_grid(nx, nx);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t), ELSA_OK);
    elsa_store_options so = elsa_store_options_default();
    so.overwrite = 1;
    so.deflate = deflate;
    so.chunk_rows = chunk_rows;
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_create(ctx, path, t, &so, &s), ELSA_OK);
    for (int i = 0; i < n; i++) {
        elsa_mesh *c = NULL;
        assert_int_equal(elsa_mesh_copy(ctx, m, &c), ELSA_OK);
        tu_jitter(c, 0.08, 100 + (uint64_t)i);
        char name[32];
        snprintf(name, sizeof name, "g%02d", i);
        assert_int_equal(elsa_store_append(ctx, s, name, c->X, NULL), ELSA_OK);
        assert_int_equal(elsa_store_label_set(ctx, s, "group", i, i % 2 ? "b" : "a"), ELSA_OK);
        elsa_mesh_free(&c);
    }
    assert_int_equal(elsa_store_commit(ctx, &s), ELSA_OK);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

static void grid_store(const char *path, int n, int nx, int deflate)
{
    grid_store_chunked(path, n, nx, deflate, 1);
}

static void test_store_pca_and_mean(void **state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof path, "%s/grid.h5", dir);
    grid_store(path, 10, 5, 0);
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_OK);
    const int32_t E = elsa_store_E(s);
    const int64_t N = elsa_store_N(s);
    /* selections and their errors */
    elsa_stats_selection *sel = NULL;
    const char *w1[] = {"group=b"};
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, w1, &sel), ELSA_OK);
    assert_int_equal(sel->n, 5);
    assert_int_equal(sel->rows[0], 1);
    char rn[300];
    elsa_stats_result_name("mean", sel, rn, sizeof rn);
    assert_string_equal(rn, "mean-group=b");
    elsa_stats_selection_free(&sel);
    const char *w2[] = {"group=a,b"};
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, w2, &sel), ELSA_OK);
    assert_int_equal(sel->n, 10);
    elsa_stats_selection_free(&sel);
    /* the complement, alone and with a condition */
    const char *w3[] = {"group!=a"}, *w4[] = {"group=a,b", "group!=b"};
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, w3, &sel), ELSA_OK);
    assert_int_equal(sel->n, 5);
    assert_int_equal(sel->rows[0], 1);
    assert_string_equal(sel->where, "group!=a");
    elsa_stats_selection_free(&sel);
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 2, w4, &sel), ELSA_OK);
    assert_int_equal(sel->n, 5);
    assert_int_equal(sel->rows[0], 0);
    elsa_stats_result_name("pca", sel, rn, sizeof rn);
    assert_string_equal(rn, "pca-group=a,b;group!=b");
    elsa_stats_selection_free(&sel);
    const char *bad5[] = {"group!=c"}, *bad6[] = {"group!=a,b"}, *bad7[] = {"!=a"};
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, bad5, &sel), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "no row has group = 'c'"));
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, bad6, &sel), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "no row meets group!=a,b"));
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, bad7, &sel), ELSA_EUSAGE);
    const char *bad1[] = {"colour=red"}, *bad2[] = {"group=c"}, *bad3[] = {"group"},
               *bad4[] = {"group=a", "group=b"};
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, bad1, &sel), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "no label 'colour' (labels: group)"));
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, bad2, &sel), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "values: a (5), b (5)"));
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, bad3, &sel), ELSA_EUSAGE);
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 2, bad4, &sel), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "no row meets"));
    assert_null(sel);

    /* the mean against a direct computation */
    assert_int_equal(elsa_stats_selection_all(ctx, s, &sel), ELSA_OK);
    elsa_stats_mean *m = NULL;
    assert_int_equal(elsa_stats_mean_run(ctx, s, sel, NULL, &m), ELSA_OK);
    double *L = malloc(sizeof(double) * (size_t)(N * E)), *B = malloc(sizeof(double) * (size_t)(N * E));
    assert_int_equal(elsa_store_rows(ctx, s, ELSA_STORE_LENGTHS, 0, N, L), ELSA_OK);
    assert_int_equal(elsa_store_rows(ctx, s, ELSA_STORE_BENDING, 0, N, B), ELSA_OK);
    for (int32_t e = 0; e < E; e++) {
        double a = 0, b = 0;
        for (int64_t i = 0; i < N; i++) {
            a += L[i * E + e] / (double)N;
            b += B[i * E + e] / (double)N; /* small angles: no wrapping */
        }
        assert_double_equal(m->lengths[e], a, 1e-13);
        if (isnan(B[e]))
            assert_true(isnan(m->bending[e]));
        else
            assert_double_equal(m->bending[e], b, 1e-13);
    }
    elsa_stats_mean_free(&m);

    /* PCA with the bending regression against a direct least-squares fit */
    elsa_stats_pca_options o = elsa_stats_pca_options_default();
    o.modes = 4;
    elsa_stats_pca *p = NULL;
    assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &o, &p), ELSA_OK);
    assert_int_equal(p->k, 4);
    assert_non_null(p->bending_modes);
    for (int32_t e = 0; e < E; e++) {
        if (isnan(B[e]))
            continue;
        double bm = 0;
        for (int64_t i = 0; i < N; i++)
            bm += B[i * E + e] / (double)N;
        assert_double_equal(p->bending_mean[e], bm, 1e-13);
        for (int j = 0; j < 4; j++) {
            /* with orthogonal score columns: B_ej = sum_i (b_ie - bm) s_ij / sum_i s_ij^2 */
            double num = 0, den = 0;
            for (int64_t i = 0; i < N; i++) {
                num += (B[i * E + e] - bm) * p->scores[i * 4 + j];
                den += p->scores[i * 4 + j] * p->scores[i * 4 + j];
            }
            assert_double_equal(p->bending_modes[(int64_t)e * 4 + j], num / den, 1e-10);
        }
    }
    /* k > N - 1 */
    o.modes = (int32_t)N;
    elsa_stats_pca *q = NULL;
    assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &o, &q), ELSA_EUSAGE);
    elsa_stats_selection_free(&sel);

    /* write, read back in another session */
    elsa_store *u = NULL;
    assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &u), ELSA_OK);
    assert_int_equal(elsa_stats_pca_write(ctx, u, "pca", p), ELSA_OK);
    assert_int_equal(elsa_store_commit(ctx, &u), ELSA_OK);
    elsa_store_close(&s);
    assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_OK);
    assert_int_equal(elsa_stats_pca_read(ctx, s, "pca", &q), ELSA_OK);
    assert_int_equal(q->k, 4);
    assert_int_equal(q->n, N);
    for (int64_t i = 0; i < 4 * E; i++)
        assert_true(q->modes[i] == p->modes[i]);
    for (int64_t i = 0; i < N * 4; i++)
        assert_true(q->scores[i] == p->scores[i]);
    assert_non_null(q->gram);
    assert_non_null(q->bending_modes);
    double *Lw = malloc(sizeof(double) * E), *bw = malloc(sizeof(double) * E);
    double c[4] = {0, 0, 0, 0};
    elsa_stats_pca_shape(q, 4, c, Lw, bw);
    for (int32_t e = 0; e < E; e++)
        assert_double_equal(Lw[e], p->mean[e], 1e-15);
    elsa_stats_pca_free(&q);
    assert_int_equal(elsa_stats_pca_read(ctx, s, "nothing", &q), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "run 'elsa pca' first"));
    elsa_stats_pca_free(&p);
    free(Lw);
    free(bw);
    free(L);
    free(B);
    elsa_store_close(&s);

    /* a file that is not a store */
    char txt[600];
    snprintf(txt, sizeof txt, "%s/not.h5", dir);
    tu_write_file(txt, "hello\n");
    assert_int_equal(elsa_store_open(ctx, txt, ELSA_STORE_READ, NULL, &s), ELSA_EINPUT);
    elsa_context_free(&ctx);
}

/* The data of a selection read straight from the store file (direct) equal,
 * bit for bit, those that went through the spill: mean, scales, rows, stripes
 * and Gram matrix, plain and scale-normalised, in two passes and in the
 * single pass (gram at load, not scale-normalised; not from a store in
 * chunks of 3 rows, which stripes cannot verify); a deflated store falls
 * back to the spill with the same values; the bending regression agrees
 * across the three layouts. */
static int same_or_nan(double a, double b) { return a == b || (isnan(a) && isnan(b)); }

/* a and b (m values) equal to tol times the largest |b| (0: bit for bit). */
static void assert_close_max(const double *a, const double *b, int64_t m, double tol)
{
    if (tol == 0) {
        assert_memory_equal(a, b, sizeof(double) * (size_t)m);
        return;
    }
    double big = 0;
    for (int64_t q = 0; q < m; q++)
        big = fmax(big, fabs(b[q]));
    for (int64_t q = 0; q < m; q++)
        if (!(fabs(a[q] - b[q]) <= tol * big)) {
            print_error("value %lld: %.17g against %.17g (tolerance %g of %g)\n", (long long)q,
                        a[q], b[q], tol, big);
            fail();
        }
}

static void load_data(elsa_context *ctx, const elsa_store *s, const elsa_stats_selection *sel,
                      int direct, int scale, int gram, elsa_stats_data **d)
{
    elsa_stats_data_options o = elsa_stats_data_options_default();
    o.direct = direct;
    o.scale_normalise = scale;
    o.gram = gram;
    o.stripe_bytes = 1; /* the narrowest stripes, 256 columns: the last one narrower */
    assert_int_equal(elsa_stats_data_load(ctx, s, sel, &o, d), ELSA_OK);
}

static void test_data_direct(void **state)
{
    (void)state;
    char path[600], zpath[600], cpath[600];
    snprintf(path, sizeof path, "%s/direct.h5", dir);
    snprintf(zpath, sizeof zpath, "%s/direct-deflated.h5", dir);
    snprintf(cpath, sizeof cpath, "%s/direct-chunk3.h5", dir);
    grid_store(path, 10, 13, 0); /* 533 edges */
    grid_store(zpath, 10, 13, 6);
    grid_store_chunked(cpath, 10, 13, 0, 3); /* plain, but chunks of 3 rows: not verifiable */
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL, *z = NULL, *c3 = NULL;
    assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_OK);
    assert_int_equal(elsa_store_open(ctx, zpath, ELSA_STORE_READ, NULL, &z), ELSA_OK);
    assert_int_equal(elsa_store_open(ctx, cpath, ELSA_STORE_READ, NULL, &c3), ELSA_OK);
    const char *w[] = {"group=b"}; /* rows 1, 3, 5, 7, 9 */
    elsa_stats_selection *sel = NULL;
    assert_int_equal(elsa_stats_selection_alloc(ctx, s, 1, w, &sel), ELSA_OK);
    const int64_t n = sel->n;
    const int32_t E = elsa_store_E(s);
    double *ga = malloc(sizeof(double) * (size_t)(n * n)), *gb = malloc(sizeof(double) * (size_t)(n * n));
    double *ra = malloc(sizeof(double) * (size_t)(n * E)), *rb = malloc(sizeof(double) * (size_t)(n * E));
    for (int scale = 0; scale < 2; scale++)
        for (int fallback = 0; fallback < 6; fallback++) {
            const int gram = fallback >= 2;
            elsa_stats_data *a = NULL, *b = NULL;
            load_data(ctx, fallback >= 4 ? c3 : s, sel, 1, scale, gram, &a);
            load_data(ctx, fallback % 2 ? z : s, sel, fallback % 2, scale, 0, &b);
            assert_int_equal(elsa_stats_data_direct(a), 1);
            assert_int_equal(elsa_stats_data_direct(b), 0);
            assert_int_equal(elsa_stats_data_single_pass(a), gram && !scale && fallback < 4);
            assert_int_equal(elsa_stats_data_single_pass(b), 0);
            assert_true(elsa_stats_data_stripe_width(a) == 256 && E % 256 != 0);
            /* the single pass shifts by the first row and sums the rest: its mean
             * is the same to rounding, not bit for bit */
            const int single = elsa_stats_data_single_pass(a);
            assert_close_max(elsa_stats_data_mean(a), elsa_stats_data_mean(b), E,
                             single ? 4e-16 : 0);
            assert_memory_equal(elsa_stats_data_scale(a), elsa_stats_data_scale(b),
                                sizeof(double) * (size_t)n);
            assert_int_equal(elsa_stats_data_read_rows(ctx, a, 1, n - 1, ra), ELSA_OK);
            assert_int_equal(elsa_stats_data_read_rows(ctx, b, 1, n - 1, rb), ELSA_OK);
            assert_memory_equal(ra, rb, sizeof(double) * (size_t)((n - 1) * E));
            assert_int_equal(elsa_stats_data_read_stripe(ctx, a, 3, 9, ra), ELSA_OK);
            assert_int_equal(elsa_stats_data_read_stripe(ctx, b, 3, 9, rb), ELSA_OK);
            assert_close_max(ra, rb, n * 9, single ? 1e-13 : 0);
            assert_int_equal(elsa_stats_data_gram(ctx, a, ga, NULL), ELSA_OK);
            assert_int_equal(elsa_stats_data_gram(ctx, b, gb, NULL), ELSA_OK);
            assert_close_max(ga, gb, n * n, single ? 1e-13 : 0);
            /* and the rows are the store's own, scaled */
            double *row = malloc(sizeof(double) * (size_t)E);
            assert_int_equal(elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, sel->rows[2], row),
                             ELSA_OK);
            assert_int_equal(elsa_stats_data_read_rows(ctx, a, 2, 1, ra), ELSA_OK);
            for (int32_t e = 0; e < E; e++)
                assert_true(ra[e] == row[e] / elsa_stats_data_scale(a)[2]);
            free(row);
            assert_int_equal(elsa_stats_data_read_rows(ctx, a, n - 1, 2, ra), ELSA_EUSAGE);
            elsa_stats_data_free(&a);
            elsa_stats_data_free(&b);
        }
    /* the bending regression: by stripes (plain) and by blocks of rows (deflated) */
    elsa_stats_pca_options po = elsa_stats_pca_options_default();
    po.modes = 3;
    po.data.block_bytes = 1; /* three stripes of the bending matrix */
    elsa_stats_pca *pa = NULL, *pb = NULL;
    assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &pa), ELSA_OK);
    for (int other = 0; other < 2; other++) { /* deflated: by rows; chunks of 3: rows + stripes */
        assert_int_equal(elsa_stats_pca_run(ctx, other ? c3 : z, sel, &po, &pb), ELSA_OK);
        double bmax = 0;
        for (int64_t q = 0; q < (int64_t)E * 3; q++)
            bmax = fmax(bmax, fabs(pa->bending_modes[q]));
        assert_true(bmax > 1e-3);
        for (int64_t q = 0; q < (int64_t)E * 3; q++)
            assert_double_equal(pa->bending_modes[q], pb->bending_modes[q], 1e-12 * bmax);
        for (int32_t e = 0; e < E; e++)
            assert_true(same_or_nan(pa->bending_mean[e], pb->bending_mean[e]));
        elsa_stats_pca_free(&pb);
    }
    elsa_stats_pca_free(&pa);
    /* the single pass's PCA (shifted by the first row, double-centred) and the
     * spill's (centred by the mean) agree in every mode */
    po = elsa_stats_pca_options_default();
    po.bending = 0;
    assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &pa), ELSA_OK);
    po.data.direct = 0;
    assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &pb), ELSA_OK);
    assert_int_equal(pa->k, n - 1);
    assert_int_equal(pb->k, n - 1);
    assert_close_max(pa->mean, pb->mean, E, 4e-16);
    assert_close_max(pa->variances, pb->variances, pa->k, 1e-13);
    assert_close_max(pa->modes, pb->modes, (int64_t)pa->k * E, 1e-11);
    assert_close_max(pa->scores, pb->scores, n * pa->k, 1e-12);
    elsa_stats_pca_free(&pa);
    elsa_stats_pca_free(&pb);
    free(ga);
    free(gb);
    free(ra);
    free(rb);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_store_close(&z);
    elsa_store_close(&c3);
    elsa_context_free(&ctx);
}

/* The single pass shifts the rows by the first one, forms the Gram matrix
 * of the shifted rows and double-centres it; the modes then need the
 * shift's part taken out (an eigenvector's small spurious component along
 * 1, at most about eps |G| / lambda, is multiplied by n (mean - shift)).
 * Tested where it shows: the first row far from the others (lengths 1.4
 * times) and a mode of variance 1e-9 of the largest (two rows 3e-5 apart),
 * against the spill's PCA, which centres by the mean. */
static void test_single_pass_shift(void **state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof path, "%s/shift.h5", dir);
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_grid(9, 9);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t), ELSA_OK);
    elsa_store_options so = elsa_store_options_default();
    so.overwrite = 1;
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_create(ctx, path, t, &so, &s), ELSA_OK);
    elsa_mesh *c = NULL;
    for (int i = 0; i < 6; i++) {
        if (i < 5) {
            elsa_mesh_free(&c);
            assert_int_equal(elsa_mesh_copy(ctx, m, &c), ELSA_OK);
            tu_jitter(c, 0.08, 300 + (uint64_t)i);
        } else {
            tu_jitter(c, 1e-5, 399); /* row 5: row 4 a little moved */
        }
        for (int32_t q = 0; i == 0 && q < 3 * m->V; q++)
            c->X[q] *= 1.4;
        char name[32];
        snprintf(name, sizeof name, "r%d", i);
        assert_int_equal(elsa_store_append(ctx, s, name, c->X, NULL), ELSA_OK);
    }
    elsa_mesh_free(&c);
    assert_int_equal(elsa_store_commit(ctx, &s), ELSA_OK);
    assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_OK);
    elsa_stats_selection *sel = NULL;
    assert_int_equal(elsa_stats_selection_all(ctx, s, &sel), ELSA_OK);
    const int32_t E = elsa_store_E(s);
    elsa_stats_pca_options po = elsa_stats_pca_options_default();
    po.bending = 0;
    po.modes = 5;
    elsa_stats_pca *pa = NULL, *pb = NULL;
    assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &pa), ELSA_OK);
    po.data.direct = 0;
    assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &pb), ELSA_OK);
    assert_true(pa->variances[4] < 1e-8 * pa->variances[0]);
    assert_true(pa->variances[4] > 1e-10 * pa->variances[0]);
    assert_close_max(pa->variances, pb->variances, 5, 1e-13);
    assert_close_max(pa->mean, pb->mean, E, 4e-16);
    assert_close_max(pa->modes, pb->modes, 4 * (int64_t)E, 1e-13);
    /* the small mode to 1e-6 (without the shift's part taken out: 5e-4) */
    assert_close_max(pa->modes + 4 * (int64_t)E, pb->modes + 4 * (int64_t)E, E, 1e-6);
    assert_close_max(pa->scores, pb->scores, 6 * 5, 1e-11);
    elsa_stats_pca_free(&pa);
    elsa_stats_pca_free(&pb);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

/* The single pass refuses what the two passes refuse: a length that is not
 * positive (written into the store through HDF5, checksum and all) names its
 * row and edge; one flipped bit in the file is a checksum mismatch, also for
 * the PCA; nothing is returned.  A flipped bit in a bending angle fails the
 * PCA's bending regression (by stripes too) and nothing else. */
static void test_single_pass_errors(void **state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof path, "%s/single.h5", dir);
    elsa_context *ctx = elsa_context_alloc();
    for (int damage = 0; damage < 3; damage++) {
        grid_store(path, 6, 13, 0); /* 533 edges: three stripes of 256 columns */
        elsa_store *s = NULL;
        elsa_stats_selection *sel = NULL;
        double v = 0;
        assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_OK);
        {
            double row[600];
            assert_int_equal(elsa_store_row(ctx, s, damage == 2 ? ELSA_STORE_BENDING
                                                                : ELSA_STORE_LENGTHS, 3, row),
                             ELSA_OK);
            v = row[300];
            assert_false(isnan(v)); /* an interior edge */
        }
        elsa_store_close(&s);
        if (!damage) { /* length 300 of row 1 := -0.5, through HDF5 (the first worker's
                        half of the rows; the flipped bits are in the second's) */
            hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
            hid_t ds = H5Dopen2(f, "/shapes/lengths", H5P_DEFAULT);
            hid_t fs = H5Dget_space(ds);
            hsize_t start[2] = {1, 300}, count[2] = {1, 1};
            H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
            hid_t ms = H5Screate_simple(2, count, NULL);
            const double bad = -0.5;
            assert_true(H5Dwrite(ds, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &bad) >= 0);
            H5Sclose(ms);
            H5Sclose(fs);
            H5Dclose(ds);
            H5Fclose(f);
        } else { /* the lowest bit of that length flipped in the file's bytes */
            tu_flip_double_bit(path, v);
        }
        assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_OK);
        assert_int_equal(elsa_stats_selection_all(ctx, s, &sel), ELSA_OK);
        elsa_stats_pca_options po = elsa_stats_pca_options_default();
        po.modes = 2;
        elsa_stats_pca *p = NULL;
        if (damage == 2) {
            po.bending = 0;
            assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &p), ELSA_OK);
            elsa_stats_pca_free(&p);
            po.bending = 1;
            assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &p), ELSA_EINPUT);
            assert_non_null(strstr(elsa_context_message(ctx),
                                   "/shapes/bending: row 3: checksum mismatch"));
            assert_null(p);
            elsa_stats_selection_free(&sel);
            elsa_store_close(&s);
            continue;
        }
        const char *want = damage ? "/shapes/lengths: row 3: checksum mismatch"
                                  : "row 1: edge 300 has length -0.5 (outside the lengths elsa takes";
        elsa_stats_data *d = NULL;
        elsa_stats_data_options o = elsa_stats_data_options_default();
        o.stripe_bytes = 1;
        o.gram = 1;
        assert_int_equal(elsa_stats_data_load(ctx, s, sel, &o, &d), ELSA_EINPUT);
        print_message("  expected error: %s\n", elsa_context_message(ctx));
        assert_non_null(strstr(elsa_context_message(ctx), want));
        assert_null(d);
        o.gram = 0; /* the two passes agree (HDF5's own check for the flipped bit) */
        assert_int_equal(elsa_stats_data_load(ctx, s, sel, &o, &d), ELSA_EINPUT);
        assert_non_null(strstr(elsa_context_message(ctx), damage ? "Fletcher32" : want));
        assert_null(d);
        assert_int_equal(elsa_stats_pca_run(ctx, s, sel, &po, &p), ELSA_EINPUT);
        assert_non_null(strstr(elsa_context_message(ctx), want));
        assert_null(p);
        elsa_stats_selection_free(&sel);
        elsa_store_close(&s);
    }
    elsa_context_free(&ctx);
}

/* Validity of walked lengths: report, shrink, clamp via interp. */
static void test_validity(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_icosahedron();
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t), ELSA_OK);
    double *L = malloc(sizeof(double) * t->E), *T = malloc(sizeof(double) * t->E),
           *O = malloc(sizeof(double) * t->E);
    elsa_mesh_edge_lengths(t, m->X, L);
    elsa_stats_validity v;
    elsa_stats_validity_check(t, L, &v);
    assert_true(v.valid);
    assert_true(v.worst_excess < -0.4);
    memcpy(T, L, sizeof(double) * t->E);
    T[3] = 3.0 * L[3];  /* violates the faces at edge 3 by about 50% */
    T[7] = -0.25;
    elsa_stats_validity_check(t, T, &v);
    assert_false(v.valid);
    assert_int_equal(v.nonpositive, 1);
    assert_int_equal(v.first_nonpositive, 7);
    assert_true(v.bad_faces >= 2);
    char text[400];
    elsa_stats_validity_text(&v, text, sizeof text);
    assert_non_null(strstr(text, "1 length outside [1e-30, 1e+30]"));
    assert_non_null(strstr(text, "faces violate the triangle inequality"));
    /* one face: the verb agrees */
    elsa_stats_validity one = v;
    one.nonpositive = 0;
    one.bad_faces = 1;
    elsa_stats_validity_text(&one, text, sizeof text);
    assert_non_null(strstr(text, "1 face violates the triangle inequality"));
    double step = 0;
    assert_int_equal(elsa_stats_shrink(ctx, t, L, T, 30, O, &step), ELSA_OK);
    assert_true(step < 1 && step >= 0.125);
    elsa_stats_validity_check(t, O, &v);
    assert_true(v.valid);
    assert_int_equal(elsa_stats_shrink(ctx, t, T, L, 30, O, &step), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "starting point is itself invalid"));
    free(L);
    free(T);
    free(O);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

/* The expression change on synthetic faces points along the true one. */
/* Commits the store being written, reopens it for reading and computes
 * its neutral -> happy change (eo is set to that). */
static elsa_stats_expression *commit_and_express(elsa_context *ctx, elsa_store **s,
                                                 const char *path,
                                                 elsa_stats_expression_options *eo)
{
    assert_int_equal(elsa_store_commit(ctx, s), ELSA_OK);
    assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, s), ELSA_OK);
    eo->from = "neutral";
    eo->to = "happy";
    elsa_stats_expression *x = NULL;
    assert_int_equal(elsa_stats_expression_run(ctx, *s, eo, &x), ELSA_OK);
    return x;
}

static void test_expression_faces(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 6;
    fo.vertices = 400;
    fo.seed = 3;
    elsa_synth_set *set = NULL;
    assert_int_equal(elsa_synth_faces(ctx, &fo, &set), ELSA_OK);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t), ELSA_OK);
    char path[600];
    snprintf(path, sizeof path, "%s/faces.h5", dir);
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_create(ctx, path, t, NULL, &s), ELSA_OK);
    double *X = malloc(sizeof(double) * 3 * (size_t)set->V);
    int64_t row = 0;
    for (int32_t i = 0; i < set->n; i++) {
        /* leave out s0004's happy face: that subject must be skipped */
        if (!strcmp(set->names[i], "s0004_happy"))
            continue;
        assert_int_equal(elsa_synth_set_positions(ctx, set, i, X), ELSA_OK);
        assert_int_equal(elsa_store_append(ctx, s, set->names[i], X, NULL), ELSA_OK);
        for (int32_t k = 0; k < set->n_keys; k++)
            assert_int_equal(elsa_store_label_set(ctx, s, set->keys[k], row,
                                                  set->values[i * set->n_keys + k]),
                             ELSA_OK);
        row++;
    }
    elsa_stats_expression_options eo = elsa_stats_expression_options_default();
    elsa_stats_expression *x = commit_and_express(ctx, &s, path, &eo);
    assert_int_equal(x->n_pairs, 5);
    assert_int_equal(x->n_skipped, 1);
    assert_string_equal(x->skipped[0], "s0004");
    assert_string_equal(x->skipped_reason[0], "no 'happy' row");
    /* the true effect: the mean identity, neutral -> happy at intensity 0.75 */
    const int32_t E = t->E;
    double *L0 = malloc(sizeof(double) * E), *L1 = malloc(sizeof(double) * E);
    elsa_synth_face_params zero = {0, 0, 0, 0, 0};
    assert_int_equal(elsa_synth_face_shape(ctx, set, &zero, ELSA_SYNTH_NEUTRAL, 0, X), ELSA_OK);
    elsa_mesh_edge_lengths(t, X, L0);
    assert_int_equal(elsa_synth_face_shape(ctx, set, &zero, ELSA_SYNTH_HAPPY, 0.75, X), ELSA_OK);
    elsa_mesh_edge_lengths(t, X, L1);
    double dd = 0, nd = 0, nt = 0;
    for (int32_t e = 0; e < E; e++) {
        double te = L1[e] - L0[e];
        dd += te * x->delta[e];
        nd += x->delta[e] * x->delta[e];
        nt += te * te;
    }
    double cosine = dd / sqrt(nd * nt);
    print_message("expression: cosine with the true direction %.6f, |delta| %.4g vs %.4g\n",
                  cosine, sqrt(nd), sqrt(nt));
    assert_true(cosine > 0.95);
    /* neutral -> angry against the happy direction: clearly different */
    elsa_stats_expression_free(&x);
    /* one subject's from shape */
    double *Ls = malloc(sizeof(double) * E);
    int64_t r = -1;
    assert_int_equal(elsa_stats_expression_subject(ctx, s, &eo, "s0004", Ls, NULL, &r), ELSA_OK);
    assert_true(r >= 0);
    assert_int_equal(elsa_stats_expression_subject(ctx, s, &eo, "s9999", Ls, NULL, &r),
                     ELSA_EINPUT);
    /* bad inputs */
    eo.to = "sleepy";
    assert_int_equal(elsa_stats_expression_run(ctx, s, &eo, &x), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "sleepy"));
    eo.to = "neutral";
    assert_int_equal(elsa_stats_expression_run(ctx, s, &eo, &x), ELSA_EUSAGE);
    eo.to = "happy";
    eo.pair_by = "person";
    assert_int_equal(elsa_stats_expression_run(ctx, s, &eo, &x), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "no label 'person'"));
    assert_null(x);
    elsa_store_close(&s);
    free(X);
    free(L0);
    free(L1);
    free(Ls);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
}

/* Realising a change: lengths add factor times delta, angles add factor
 * times the angle change and wrap to (-pi, pi], boundary angles stay NaN;
 * the default name joins the conditions and replaces '/'. */
static void test_expression_realise(void **state)
{
    (void)state;
    double delta[3] = {0.25, -0.5, 1.125}, bd[3] = {0.75, 2.5, 0.3};
    elsa_stats_expression x;
    memset(&x, 0, sizeof x);
    x.E = 3;
    x.delta = delta;
    x.bending_delta = bd;
    const double base[3] = {2.385, 1.75, 0.5};
    double L[3], beta[3] = {0.5, 2.9, NAN};
    elsa_stats_expression_realise(&x, base, -1.5, L, beta);
    assert_double_equal(L[0], 2.385 - 0.375, 1e-15);
    assert_double_equal(L[1], 1.75 + 0.75, 1e-15);
    assert_double_equal(L[2], 0.5 - 1.6875, 1e-15);
    assert_double_equal(beta[0], 0.5 - 1.125, 1e-15);
    assert_double_equal(beta[1], 2.9 - 3.75, 1e-15);
    assert_true(isnan(beta[2]));
    double b2[3] = {3.0, -3.0, 0.0}, L2[3];
    elsa_stats_expression_realise(&x, base, 1.0, L2, b2); /* past pi: wraps */
    assert_double_equal(b2[0], 3.75 - 2 * M_PI, 1e-12);
    assert_double_equal(b2[1], -0.5, 1e-12);
    assert_double_equal(b2[2], 0.3, 1e-15);
    memcpy(L2, base, sizeof L2); /* in place */
    elsa_stats_expression_realise(&x, L2, 2.0, L2, b2);
    assert_double_equal(L2[2], 0.5 + 2.25, 1e-15);

    elsa_stats_expression_options o = elsa_stats_expression_options_default();
    o.from = "neutral";
    o.to = "a/b";
    char name[64];
    elsa_stats_expression_name(&o, name, sizeof name);
    assert_string_equal(name, "expr-neutral-a_b");
    const char *where[2] = {"subject!=s3", "site=x/y"};
    o.n_where = 2;
    o.where = where;
    elsa_stats_expression_name(&o, name, sizeof name);
    assert_string_equal(name, "expr-neutral-a_b-subject!=s3;site=x_y");
    elsa_stats_expression_name(&o, name, 8);
    assert_string_equal(name, "expr-ne");
}

/* The vertex-space reference of an expression change: subject b is subject
 * a moved rigidly, so the change made on the mean (or on b) is a's (b's)
 * own `to` mesh exactly. */
static void test_expression_reference(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_grid(6, 5);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t), ELSA_OK);
    const int32_t V = m->V;
    double *X[4];
    for (int k = 0; k < 4; k++)
        X[k] = malloc(sizeof(double) * 3 * V);
    const double c = cos(0.7), sn = sin(0.7), R[9] = {c, -sn, 0, sn, c, 0, 0, 0, 1};
    const double tr[3] = {3, -1, 2};
    memcpy(X[0], m->X, sizeof(double) * 3 * V);
    memcpy(X[1], m->X, sizeof(double) * 3 * V);
    for (int32_t v = 0; v < V; v++) /* a smile: lift the middle */
        X[1][3 * v + 2] += 0.2 * sin(M_PI * X[1][3 * v]) * X[1][3 * v + 1];
    for (int k = 0; k < 2; k++) {
        memcpy(X[2 + k], X[k], sizeof(double) * 3 * V);
        elsa_rigid_apply(V, X[2 + k], R, tr);
    }
    char path[600];
    snprintf(path, sizeof path, "%s/reference.h5", dir);
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_create(ctx, path, t, NULL, &s), ELSA_OK);
    const char *names[4] = {"a_n", "a_h", "b_n", "b_h"}, *subj[4] = {"a", "a", "b", "b"};
    const char *expr[4] = {"neutral", "happy", "neutral", "happy"};
    for (int k = 0; k < 4; k++) {
        assert_int_equal(elsa_store_append(ctx, s, names[k], X[k], NULL), ELSA_OK);
        assert_int_equal(elsa_store_label_set(ctx, s, "subject", k, subj[k]), ELSA_OK);
        assert_int_equal(elsa_store_label_set(ctx, s, "expression", k, expr[k]), ELSA_OK);
    }
    elsa_stats_expression_options eo = elsa_stats_expression_options_default();
    elsa_stats_expression *x = commit_and_express(ctx, &s, path, &eo);
    assert_int_equal(x->n_pairs, 2);
    double *Y = malloc(sizeof(double) * 3 * V);
    const int64_t base[3] = {-1, 2, 2};
    const double factor[3] = {1.0, 1.0, 0.5};
    const int want[3] = {1, 3, -1};
    for (int k = 0; k < 3; k++) {
        assert_int_equal(elsa_stats_expression_reference(ctx, s, x, base[k], factor[k], Y),
                         ELSA_OK);
        for (int32_t i = 0; i < 3 * V; i++) {
            double w = want[k] >= 0 ? X[want[k]][i] : 0.5 * (X[2][i] + X[3][i]);
            assert_double_equal(Y[i], w, 1e-12);
        }
    }
    elsa_stats_expression_free(&x);
    elsa_store_close(&s);
    for (int k = 0; k < 4; k++)
        free(X[k]);
    free(Y);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

static void test_compare(void **state)
{
    (void)state;
    const int64_t n = 12;
    double P[24], A[144], B[144], C[144];
    for (int i = 0; i < 24; i++)
        P[i] = urand();
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = 0; j < n; j++) {
            double dx = P[2 * i] - P[2 * j], dy = P[2 * i + 1] - P[2 * j + 1];
            A[i * n + j] = sqrt(dx * dx + dy * dy);
            B[i * n + j] = A[i * n + j] * A[i * n + j]; /* monotone: Spearman 1 */
            C[i * n + j] = i == j ? 0 : 1 + urand();
        }
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = 0; j < i; j++)
            C[i * n + j] = C[j * n + i];
    elsa_context *ctx = elsa_context_alloc();
    elsa_stats_comparison r;
    assert_int_equal(elsa_stats_compare(ctx, n, A, B, 199, 5, 1, &r), ELSA_OK);
    assert_double_equal(r.spearman, 1.0, 1e-14);
    assert_true(r.pearson < 1 && r.pearson > 0.8);
    assert_double_equal(r.mantel_p, 1.0 / 200, 1e-15);
    assert_double_equal(r.nearest_agreement, 1.0, 0);
    assert_int_equal(elsa_stats_compare(ctx, n, A, C, 199, 5, 1, &r), ELSA_OK);
    assert_true(fabs(r.spearman) < 0.5 && r.mantel_p > 0.01);
    double ranks[5], x[5] = {3, 1, 3, 2, 5};
    assert_int_equal(elsa_stats_ranks(ctx, 5, x, ranks), ELSA_OK);
    assert_double_equal(ranks[0], 3.5, 0);
    assert_double_equal(ranks[1], 1, 0);
    assert_double_equal(ranks[4], 5, 0);
    assert_int_equal(elsa_stats_compare(ctx, 2, A, B, 10, 1, 1, &r), ELSA_EUSAGE);
    C[5] = NAN;
    assert_int_equal(elsa_stats_compare(ctx, n, A, C, 10, 1, 1, &r), ELSA_EINPUT);
    elsa_context_free(&ctx);
}

/* Allocation failures anywhere in a PCA are reported, never crash or leak. */
static void test_fault_injection(void **state)
{
    (void)state;
    const int64_t n = 6;
    const int32_t E = 40;
    double X[240];
    for (int i = 0; i < 240; i++)
        X[i] = 1 + urand();
    elsa_context *ctx = elsa_context_alloc();
    for (long f = 1; f < 200; f++) {
        elsa_context_fail_allocation(ctx, f, 0);
        elsa_stats_data *d = NULL;
        elsa_stats_pca *p = NULL;
        int rc = elsa_stats_data_from_matrix(ctx, n, E, X, NULL, &d);
        if (!rc)
            rc = elsa_stats_pca_data(ctx, d, NULL, &p);
        double g[3];
        if (!rc)
            rc = elsa_stats_generalisation(ctx, p, 3, g, NULL);
        elsa_stats_pca_free(&p);
        elsa_stats_data_free(&d);
        long used = elsa_context_fail_allocation(ctx, 0, 0);
        if (rc == ELSA_OK && used < f)
            break;
        assert_int_equal(rc, ELSA_ENOMEM);
    }
    elsa_context_free(&ctx);
}

static int setup(void **state)
{
    (void)state;
    tu_tmpdir(dir, sizeof dir);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    tu_rmdir_all(dir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_modes_gram),
        cmocka_unit_test(test_known_modes_covariance),
        cmocka_unit_test(test_dense_and_paths),
        cmocka_unit_test(test_distances),
        cmocka_unit_test(test_quality),
        cmocka_unit_test(test_store_pca_and_mean),
        cmocka_unit_test(test_data_direct),
        cmocka_unit_test(test_single_pass_errors),
        cmocka_unit_test(test_single_pass_shift),
        cmocka_unit_test(test_validity),
        cmocka_unit_test(test_expression_faces),
        cmocka_unit_test(test_expression_realise),
        cmocka_unit_test(test_expression_reference),
        cmocka_unit_test(test_compare),
        cmocka_unit_test(test_fault_injection),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
