/* elsa stats: PCA by the Gram trick (or the covariance), modes, scores and
 * the bending regression; reading and writing the model in a store. */
#include "stats/pca.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "interp/combine.h"
#include "linalg/blas_threads_internal.h"
#include "stats/stats_internal.h"

elsa_stats_pca_options elsa_stats_pca_options_default(void)
{
    elsa_stats_pca_options o;
    memset(&o, 0, sizeof o);
    o.method = ELSA_STATS_PCA_AUTO;
    o.bending = 1;
    o.keep_gram = -1; /* auto: n <= 4096 */
    o.data = elsa_stats_data_options_default();
    return o;
}

void elsa_stats_pca_free(elsa_stats_pca **p)
{
    if (!p || !*p)
        return;
    elsa_stats_pca *q = *p;
    elsa_free(q->rows);
    elsa_free(q->mean);
    elsa_free(q->modes);
    elsa_free(q->variances);
    elsa_free(q->explained);
    elsa_free(q->cumulative);
    elsa_free(q->scores);
    elsa_free(q->scale);
    elsa_free(q->row_norms2);
    elsa_free(q->gram);
    elsa_free(q->bending_mean);
    elsa_free(q->bending_modes);
    elsa_free(q);
    *p = NULL;
}

/* Allocates the arrays of a model of n rows, E edges, k modes. */
static int pca_alloc(elsa_context *ctx, int64_t n, int32_t E, int32_t k, int gram, int bending,
                     elsa_stats_pca **out)
{
    elsa_stats_pca *p = elsa_malloc(ctx, 1, sizeof *p);
    if (!p)
        return ELSA_ENOMEM;
    p->n = n;
    p->E = E;
    p->k = k;
    size_t kk = (size_t)(k > 0 ? k : 1);
    p->rows = elsa_malloc(ctx, (size_t)n, sizeof *p->rows);
    p->mean = elsa_malloc(ctx, (size_t)E, sizeof(double));
    p->modes = elsa_malloc_large(ctx, kk * (size_t)E, sizeof(double));
    p->variances = elsa_malloc(ctx, kk, sizeof(double));
    p->explained = elsa_malloc(ctx, kk, sizeof(double));
    p->cumulative = elsa_malloc(ctx, kk, sizeof(double));
    p->scores = elsa_malloc(ctx, (size_t)n * kk, sizeof(double));
    p->scale = elsa_malloc(ctx, (size_t)n, sizeof(double));
    p->row_norms2 = elsa_malloc(ctx, (size_t)n, sizeof(double));
    int ok = p->rows && p->mean && p->modes && p->variances && p->explained && p->cumulative &&
             p->scores && p->scale && p->row_norms2;
    if (ok && gram)
        ok = (p->gram = elsa_malloc(ctx, (size_t)(n * n), sizeof(double))) != NULL;
    if (ok && bending) {
        p->bending_mean = elsa_malloc(ctx, (size_t)E, sizeof(double));
        p->bending_modes = elsa_malloc(ctx, (size_t)E * kk, sizeof(double));
        ok = p->bending_mean && p->bending_modes;
    }
    if (!ok) {
        elsa_stats_pca_free(&p);
        return ELSA_ENOMEM;
    }
    *out = p;
    return ELSA_OK;
}

/* Top-k eigenpairs of the symmetric m x m matrix A, in decreasing order:
 * values w (k), vectors Z (m x k row-major, column j for w[j]).  A's lower
 * triangle (row-major), its diagonal included, is destroyed; the strict
 * upper triangle is left as it was (restore_lower puts A back).  LAPACK
 * sees A column-major, its upper triangle: LAPACKE's row-major interface
 * would transpose A into a fresh m x m buffer on every call (page faults
 * on first touch cost more than the copy). */
static int top_eigen(elsa_context *ctx, int64_t m, double *A, int32_t k, double *w, double *Z)
{
    lapack_int found = 0;
    lapack_int *isuppz = elsa_malloc(ctx, 2 * (size_t)k, sizeof *isuppz);
    double *wa = elsa_malloc(ctx, (size_t)m, sizeof *wa);
    double *Zc = elsa_malloc(ctx, (size_t)m * (size_t)k, sizeof *Zc);
    lapack_int info = -1;
    if (isuppz && wa && Zc)
        info = LAPACKE_dsyevr(LAPACK_COL_MAJOR, 'V', 'I', 'U', (lapack_int)m, A, (lapack_int)m,
                              0.0, 0.0, (lapack_int)(m - k + 1), (lapack_int)m, 0.0, &found, wa,
                              Zc, (lapack_int)m, isuppz);
    int rc = !isuppz || !wa || !Zc ? ELSA_ENOMEM : ELSA_OK;
    if (!rc && (info != 0 || found != k))
        rc = elsa_error(ctx, ELSA_ENUMERIC, "the eigensolver (LAPACK dsyevr) failed on the "
                        "%lld x %lld matrix (info %d, %d of %d eigenpairs)", (long long)m,
                        (long long)m, (int)info, (int)found, k);
    /* ascending -> descending, column-major -> row-major */
    for (int32_t j = 0; j < k && !rc; j++) {
        w[j] = wa[k - 1 - j];
        const double *z = Zc + (int64_t)(k - 1 - j) * m;
        for (int64_t i = 0; i < m; i++)
            Z[i * k + j] = z[i];
    }
    elsa_free(isuppz);
    elsa_free(wa);
    elsa_free(Zc);
    return rc;
}

/* Undoes top_eigen on a symmetric A: the lower triangle from the upper,
 * the diagonal from diag. */
static void restore_lower(int64_t m, double *A, const double *diag)
{
    for (int64_t i = 0; i < m; i++) {
        for (int64_t j = 0; j < i; j++)
            A[i * m + j] = A[j * m + i];
        A[i * m + i] = diag[i];
    }
}

/* The number of modes with variance above the rank tolerance. */
static int32_t numerical_rank(const double *lambda, int32_t k)
{
    int32_t r = 0;
    while (r < k && lambda[r] > ELSA_STATS_PCA_RANK_TOL * lambda[0] && lambda[r] > 0)
        r++;
    return r;
}

/* The numerical rank r of the k eigenvalues lambda of n rows: an error when
 * it is 0 (identical rows), or below k when k modes were asked for. */
static int modes_of_variance(elsa_context *ctx, const double *lambda, int32_t k, int64_t n,
                             int asked, int32_t *r)
{
    *r = numerical_rank(lambda, k);
    if (*r == 0)
        return elsa_error(ctx, ELSA_EINPUT, "PCA: the %lld selected rows are all identical "
                          "(zero variance)", (long long)n);
    if (*r < k && asked)
        return elsa_error(ctx, ELSA_EINPUT, "PCA: mode %d has zero variance: the %lld rows "
                          "span only %d dimensions (ask for modes = %d or fewer)", *r + 1,
                          (long long)n, *r, *r);
    return ELSA_OK;
}

/* The modes from the stripes: phi = Y^T (V Lambda^-1/2), columns c0.. at a
 * time, each worker half of them. */
typedef struct modes_pass {
    const elsa_stats_data *d;
    const double *V; /* n x k */
    int32_t k;
    double *modes;   /* k x E */
} modes_pass;

/* The pass formed Y_s^T V with Y_s the rows less the shift c; the centred
 * rows are Y = Y_s - 1 (mean - c)^T, so Y^T V = Y_s^T V - (mean - c)
 * (1^T V) (zero when the shift is the mean). */
static void unshift_modes(const elsa_stats_data *d, const double *V, int32_t k, double *modes)
{
    const int64_t n = elsa_stats_data_n(d);
    const int32_t E = elsa_stats_data_E(d);
    const double *m = elsa_stats_data_mean(d), *c = stats_data_shift(d);
    for (int32_t j = 0; j < k; j++) {
        double s = 0;
        for (int64_t i = 0; i < n; i++)
            s += V[i * k + j];
        double *phi = modes + (int64_t)j * E;
        for (int32_t e = 0; e < E; e++)
            phi[e] -= (m[e] - c[e]) * s;
    }
}

static int modes_fill(elsa_context *ctx, void *arg, int part, int64_t i0, int64_t count,
                      int32_t c0, int32_t wc, double *X)
{
    (void)part;
    return stats_data_read_shifted(ctx, ((const modes_pass *)arg)->d, i0, count, c0, wc, X);
}

static void modes_use(void *arg, int part, int32_t c0, int32_t wc, const double *S)
{
    const modes_pass *m = arg;
    const int32_t h = wc / 2, j0 = part ? h : 0, cnt = part ? wc - h : h;
    if (cnt > 0)
        cblas_dgemm(CblasRowMajor, CblasTrans, CblasNoTrans, m->k, cnt,
                    (int)elsa_stats_data_n(m->d), 1.0, m->V, m->k, S + j0, wc, 0.0,
                    m->modes + c0 + j0, elsa_stats_data_E(m->d));
}

/* The Gram matrix G of the model (computed unless given), the rows' squared
 * norms on its diagonal and the total variance. */
static int pca_gram(elsa_context *ctx, const elsa_stats_data *d, int given, elsa_stats_pca *p)
{
    const int64_t n = elsa_stats_data_n(d);
    const int32_t E = elsa_stats_data_E(d);
    const double t = elsa_now();
    int rc = ELSA_OK;
    p->gram_flops = (double)n * (double)(n + 1) * (double)E;
    if (!given)
        rc = elsa_stats_data_gram(ctx, d, p->gram, NULL);
    p->seconds_gram = elsa_now() - t + elsa_stats_data_seconds_gram(d);
    double tr = 0;
    for (int64_t i = 0; i < n && !rc; i++) {
        p->row_norms2[i] = p->gram[i * n + i];
        tr += p->row_norms2[i];
    }
    p->total_variance = tr / (double)(n - 1);
    return rc;
}

/* The Gram method: eigenpairs of G, then phi_j = Y^T v_j / sqrt(lambda_j)
 * in a pass over the stripes (buffer S, may be NULL).  *k drops to the
 * modes of non-zero variance when the modes were not asked for. */
static int pca_by_gram(elsa_context *ctx, const elsa_stats_data *d,
                       const elsa_stats_pca_options *o, double *S, double *lambda, int32_t *kp,
                       elsa_stats_pca *p)
{
    const int64_t n = elsa_stats_data_n(d);
    const int32_t E = elsa_stats_data_E(d);
    int32_t k = *kp;
    double *V = elsa_malloc(ctx, (size_t)(n * k), sizeof *V);
    if (!V)
        return ELSA_ENOMEM;
    double t = elsa_now();
    /* on G itself, which comes back whole */
    int rc = top_eigen(ctx, n, p->gram, k, lambda, V);
    restore_lower(n, p->gram, p->row_norms2);
    p->seconds_eigen = elsa_now() - t;
    t = elsa_now();
    int32_t r = 0;
    if (!rc)
        rc = modes_of_variance(ctx, lambda, k, n, o->modes != 0, &r);
    if (!rc && r < k) { /* auto: keep the modes of non-zero variance */
        for (int64_t i = 0; i < n; i++)
            memmove(V + i * r, V + i * k, sizeof(double) * (size_t)r);
        k = p->k = r;
    }
    for (int32_t j = 0; j < k && !rc; j++) {
        double f = 1.0 / sqrt(lambda[j]);
        for (int64_t i = 0; i < n; i++)
            V[i * k + j] *= f; /* V Lambda^-1/2 */
    }
    modes_pass mp = {d, V, k, p->modes};
    stats_stripe_job job = {n, E, elsa_stats_data_stripe_width(d), modes_fill, NULL, modes_use,
                            &mp, S};
    if (!rc)
        rc = stats_stripe_pass(ctx, &job);
    if (!rc)
        unshift_modes(d, V, k, p->modes);
    for (int64_t i = 0; i < n && !rc; i++)
        for (int32_t j = 0; j < k; j++)
            p->scores[i * k + j] = V[i * k + j] * lambda[j]; /* sqrt(l) v_ij */
    p->seconds_modes = elsa_now() - t;
    elsa_free(V);
    *kp = k;
    return rc;
}

/* Rows i..i+cnt-1 of d minus the mean mu (E each) into R (cnt x E). */
static int centred_rows(elsa_context *ctx, const elsa_stats_data *d, int64_t i, int64_t cnt,
                        const double *mu, double *R)
{
    int rc = elsa_stats_data_read_rows(ctx, d, i, cnt, R);
    const int64_t E = elsa_stats_data_E(d);
    for (int64_t q = 0; q < cnt * E && !rc; q++)
        R[q] -= mu[q % E];
    return rc;
}

/* The covariance method: the E x E scatter over blocks of rows, its
 * eigenpairs, then the scores in a second pass over the rows.  *k drops to
 * the modes of non-zero variance when the modes were not asked for. */
static int pca_by_covariance(elsa_context *ctx, const elsa_stats_data *d,
                             const elsa_stats_pca_options *o, double *lambda, int32_t *kp,
                             elsa_stats_pca *p)
{
    const int64_t n = elsa_stats_data_n(d);
    const int32_t E = elsa_stats_data_E(d);
    int32_t k = *kp;
    int64_t b = ((int64_t)4 << 20) / (8 * (int64_t)E);
    b = b < 1 ? 1 : b > n ? n : b;
    double *A = elsa_malloc(ctx, (size_t)E * (size_t)E, sizeof *A);
    double *V = elsa_malloc(ctx, (size_t)E * (size_t)k, sizeof *V);
    double *R = elsa_malloc(ctx, (size_t)(b * E), sizeof *R);
    int rc = A && V && R ? ELSA_OK : ELSA_ENOMEM;
    double t = elsa_now();
    const double *mu = elsa_stats_data_mean(d);
    for (int64_t i = 0; i < n && !rc; i += b) {
        int64_t cnt = n - i < b ? n - i : b;
        rc = centred_rows(ctx, d, i, cnt, mu, R);
        if (!rc)
            cblas_dsyrk(CblasRowMajor, CblasLower, CblasTrans, E, (int)cnt, 1.0, R, E,
                        i ? 1.0 : 0.0, A, E);
    }
    if (!rc && !p->gram) {
        double tr = 0;
        for (int32_t e = 0; e < E; e++)
            tr += A[(int64_t)e * E + e];
        p->total_variance = tr / (double)(n - 1);
    }
    if (!rc)
        p->gram_flops = (double)E * (double)(E + 1) * (double)n;
    p->seconds_gram += elsa_now() - t;
    t = elsa_now();
    if (!rc)
        rc = top_eigen(ctx, E, A, k, lambda, V);
    p->seconds_eigen = elsa_now() - t;
    t = elsa_now();
    int32_t r = 0;
    if (!rc)
        rc = modes_of_variance(ctx, lambda, k, n, o->modes != 0, &r);
    if (!rc && r < k)
        p->k = r;
    for (int32_t j = 0; j < p->k && !rc; j++)
        for (int32_t e = 0; e < E; e++)
            p->modes[(int64_t)j * E + e] = V[(int64_t)e * k + j];
    k = p->k;
    for (int64_t i = 0; i < n && !rc; i += b) {
        int64_t cnt = n - i < b ? n - i : b;
        rc = centred_rows(ctx, d, i, cnt, mu, R);
        if (!rc)
            cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)cnt, k, E, 1.0, R, E,
                        p->modes, E, 0.0, p->scores + i * k, k);
        for (int64_t q = 0; q < cnt && !rc && !p->gram; q++) {
            double s2 = 0;
            for (int32_t e = 0; e < E; e++)
                s2 += R[q * E + e] * R[q * E + e];
            p->row_norms2[i + q] = s2;
        }
    }
    p->seconds_modes = elsa_now() - t;
    elsa_free(A);
    elsa_free(V);
    elsa_free(R);
    *kp = k;
    return rc;
}

/* Variances and explained fractions of the k modes of n rows, and
 * deterministic signs: the entry of largest magnitude positive.  The
 * scores' layout was written with the first k columns (the auto rank cut
 * compacted it before). */
static void pca_finish(const double *lambda, int32_t k, elsa_stats_pca *p)
{
    const int64_t n = p->n;
    const int32_t E = p->E;
    for (int32_t j = 0; j < k; j++) {
        p->variances[j] = lambda[j] / (double)(n - 1);
        p->explained[j] = p->total_variance > 0 ? p->variances[j] / p->total_variance : 0;
        p->cumulative[j] = p->explained[j] + (j ? p->cumulative[j - 1] : 0);
    }
    for (int32_t j = 0; j < k; j++) {
        double *phi = p->modes + (int64_t)j * E, big = 0;
        int32_t at = 0;
        for (int32_t e = 0; e < E; e++)
            if (fabs(phi[e]) > big) {
                big = fabs(phi[e]);
                at = e;
            }
        if (phi[at] < 0) {
            for (int32_t e = 0; e < E; e++)
                phi[e] = -phi[e];
            for (int64_t i = 0; i < n; i++)
                p->scores[i * k + j] = -p->scores[i * k + j];
        }
    }
}

/* The model of d.  gram (may be NULL): a Gram matrix of d the model may
 * take over instead of a copy (*gram is then set to NULL; what is left is
 * the caller's).  S (may be NULL): the buffer for the modes' pass over the
 * stripes (n x elsa_stats_data_stripe_width(d) doubles). */
static int pca_core(elsa_context *ctx, const elsa_stats_data *d, const elsa_stats_pca_options *o,
                    int bending, double **gram, double *S, elsa_stats_pca **out)
{
    const double t0 = elsa_now();
    const int64_t n = elsa_stats_data_n(d);
    const int32_t E = elsa_stats_data_E(d);
    if (n < 2)
        return elsa_error(ctx, ELSA_EINPUT, "PCA needs at least 2 rows, the selection has %lld",
                          (long long)n);
    const int64_t kmax64 = n - 1 < E ? n - 1 : E;
    const int32_t kmax = (int32_t)kmax64;
    if (o->modes < 0 || o->modes > kmax)
        return elsa_error(ctx, ELSA_EUSAGE, "modes = %d: %lld row%s of %d edges %s at most "
                          "%d mode%s (min(n - 1, E))", o->modes, (long long)n, n == 1 ? "" : "s",
                          E, n == 1 ? "has" : "have", kmax, kmax == 1 ? "" : "s");
    int method = o->method;
    if (method == ELSA_STATS_PCA_AUTO)
        method = n < E ? ELSA_STATS_PCA_GRAM : ELSA_STATS_PCA_COVARIANCE;
    if (method != ELSA_STATS_PCA_GRAM && method != ELSA_STATS_PCA_COVARIANCE)
        return elsa_error(ctx, ELSA_EUSAGE, "PCA: unknown method %d", o->method);
    int keep_gram = o->keep_gram < 0 ? n <= 4096 : o->keep_gram != 0;
    int32_t k = o->modes ? o->modes : kmax;
    elsa_stats_pca *p = NULL;
    const int want_gram = keep_gram || method == ELSA_STATS_PCA_GRAM;
    const int given = want_gram && gram && *gram;
    int rc = pca_alloc(ctx, n, E, k, want_gram && !given, bending, &p);
    if (rc)
        return rc;
    if (given) {
        p->gram = *gram;
        *gram = NULL;
    }
    p->method = method;
    p->scale_normalise = elsa_stats_data_scale_normalised(d);
    memcpy(p->rows, elsa_stats_data_rows(d), sizeof(int64_t) * (size_t)n);
    memcpy(p->mean, elsa_stats_data_mean(d), sizeof(double) * (size_t)E);
    memcpy(p->scale, elsa_stats_data_scale(d), sizeof(double) * (size_t)n);
    p->mean_scale = 0;
    for (int64_t i = 0; i < n; i++)
        p->mean_scale += p->scale[i] / (double)n;
    p->seconds_read = elsa_stats_data_seconds_read(d);

    double *lambda = elsa_malloc(ctx, (size_t)k, sizeof *lambda);
    rc = lambda ? ELSA_OK : ELSA_ENOMEM;
    if (!rc && p->gram)
        rc = pca_gram(ctx, d, given, p);
    if (!rc)
        rc = method == ELSA_STATS_PCA_GRAM ? pca_by_gram(ctx, d, o, S, lambda, &k, p)
                                           : pca_by_covariance(ctx, d, o, lambda, &k, p);
    if (!rc)
        pca_finish(lambda, k, p);
    elsa_free(lambda);
    if (!rc && !keep_gram) {
        elsa_free(p->gram);
        p->gram = NULL;
    }
    if (rc) {
        elsa_stats_pca_free(&p);
        return rc;
    }
    p->seconds_total = elsa_now() - t0 + p->seconds_read + elsa_stats_data_seconds_gram(d);
    *out = p;
    return ELSA_OK;
}

int elsa_stats_pca_data(elsa_context *ctx, const elsa_stats_data *d,
                        const elsa_stats_pca_options *opts, elsa_stats_pca **out)
{
    elsa_stats_pca_options dflt = elsa_stats_pca_options_default();
    return pca_core(ctx, d, opts ? opts : &dflt, 0, NULL, NULL, out);
}

int elsa_stats_pca_run(elsa_context *ctx, const elsa_store *s, const elsa_stats_selection *sel,
                       const elsa_stats_pca_options *opts, elsa_stats_pca **out)
{
    elsa_stats_pca_options dflt = elsa_stats_pca_options_default();
    if (!opts)
        opts = &dflt;
    if (sel->n < 2)
        return elsa_error(ctx, ELSA_EINPUT, "%s: PCA needs at least 2 rows, the selection (%s) "
                          "has %lld", elsa_store_path(s), sel->where[0] ? sel->where : "all",
                          (long long)sel->n);
    int64_t kmax = sel->n - 1 < elsa_store_E(s) ? sel->n - 1 : elsa_store_E(s);
    if (opts->modes < 0 || opts->modes > kmax)
        return elsa_error(ctx, ELSA_EUSAGE, "modes = %d: %lld row%s of %d edges %s at most "
                          "%lld mode%s (min(n - 1, E))", opts->modes, (long long)sel->n,
                          sel->n == 1 ? "" : "s", elsa_store_E(s), sel->n == 1 ? "has" : "have",
                          (long long)kmax, kmax == 1 ? "" : "s");
    /* the Gram matrix in the load's own pass when PCA will use it */
    elsa_stats_data_options dopt = opts->data;
    if (dopt.stripe_bytes <= 0) {
        /* stripes as large as the modes, within 8..32 MiB: fewer, longer reads
         * (a read per row per stripe) at no cost beyond O(k E) */
        int64_t k = opts->modes ? opts->modes : kmax;
        int64_t modes_bytes = 8 * k * (int64_t)elsa_store_E(s), lo = (int64_t)8 << 20;
        dopt.stripe_bytes = modes_bytes < lo ? lo : modes_bytes > 4 * lo ? 4 * lo : modes_bytes;
    }
    const int gram_method = opts->method == ELSA_STATS_PCA_GRAM ||
                            (opts->method == ELSA_STATS_PCA_AUTO && sel->n < elsa_store_E(s));
    dopt.gram = gram_method || opts->keep_gram > 0 || (opts->keep_gram < 0 && sel->n <= 4096);
    /* The passes over stripes run on two workers with single-threaded BLAS;
     * stay single-threaded in between (the n x n eigenproblem is small), or
     * OpenBLAS's idle worker spins in sched_yield into the next pass. */
    const int blas = elsa_blas_threads();
    if (gram_method)
        elsa_blas_threads_set(1);
    elsa_stats_data *d = NULL;
    int rc = elsa_stats_data_load(ctx, s, sel, &dopt, &d);
    elsa_stats_pca *p = NULL;
    /* the load's stripe buffer for the modes' pass too, and its Gram matrix
     * handed over, not copied */
    double *S = rc ? NULL : stats_data_stripes(ctx, d);
    if (!rc && !S)
        rc = ELSA_ENOMEM;
    if (!rc) {
        double *G = stats_data_take_gram(d);
        rc = pca_core(ctx, d, opts, opts->bending, &G, S, &p);
        elsa_free(G);
    }
    elsa_stats_data_free(&d);
    if (!rc && opts->bending) {
        const double t = elsa_now();
        /* W = S (S^T S)^-1: column j of the scores over (n - 1) var_j */
        double *W = elsa_malloc(ctx, (size_t)(p->n * p->k), sizeof *W);
        rc = W ? ELSA_OK : ELSA_ENOMEM;
        for (int64_t i = 0; i < p->n && !rc; i++)
            for (int32_t j = 0; j < p->k; j++)
                W[i * p->k + j] = p->scores[i * p->k + j] /
                                  ((double)(p->n - 1) * p->variances[j]);
        if (!rc)
            rc = stats_bending_pass(ctx, s, p->rows, p->n, W, p->k, dopt.stripe_bytes,
                                    p->bending_mean, p->bending_modes);
        elsa_free(W);
        p->seconds_bending = elsa_now() - t;
        p->seconds_total += p->seconds_bending;
    }
    elsa_blas_threads_set(blas);
    if (!rc)
        snprintf(p->where, sizeof p->where, "%s", sel->where);
    if (rc) {
        elsa_stats_pca_free(&p);
        return rc;
    }
    *out = p;
    return ELSA_OK;
}

/* ---- the store ---------------------------------------------------------- */

static int put(elsa_context *ctx, elsa_store *s, const char *name, const char *ds, int rank,
               int64_t d0, int64_t d1, const double *v)
{
    int64_t dims[2] = {d0, d1};
    return elsa_store_result_write(ctx, s, name, ds, rank, dims, v);
}

int elsa_stats_pca_write(elsa_context *ctx, elsa_store *s, const char *name,
                         const elsa_stats_pca *p)
{
    const int64_t n = p->n, k = p->k, E = p->E;
    double *rows = elsa_malloc(ctx, (size_t)n, sizeof *rows);
    if (!rows)
        return ELSA_ENOMEM;
    for (int64_t i = 0; i < n; i++)
        rows[i] = (double)p->rows[i];
    int rc = put(ctx, s, name, "mean", 1, E, 0, p->mean);
    if (!rc)
        rc = put(ctx, s, name, "modes", 2, k, E, p->modes);
    if (!rc)
        rc = put(ctx, s, name, "variances", 1, k, 0, p->variances);
    if (!rc)
        rc = put(ctx, s, name, "explained", 1, k, 0, p->explained);
    if (!rc)
        rc = put(ctx, s, name, "cumulative", 1, k, 0, p->cumulative);
    if (!rc)
        rc = put(ctx, s, name, "scores", 2, n, k, p->scores);
    if (!rc)
        rc = put(ctx, s, name, "rows", 1, n, 0, rows);
    if (!rc)
        rc = put(ctx, s, name, "scale", 1, n, 0, p->scale);
    if (!rc)
        rc = put(ctx, s, name, "row_norms2", 1, n, 0, p->row_norms2);
    if (!rc && p->gram)
        rc = put(ctx, s, name, "gram", 2, n, n, p->gram);
    if (!rc && p->bending_mean)
        rc = put(ctx, s, name, "bending_mean", 1, E, 0, p->bending_mean);
    if (!rc && p->bending_modes)
        rc = put(ctx, s, name, "bending_modes", 2, E, k, p->bending_modes);
    elsa_free(rows);
    char path[ELSA_STORE_STRING_MAX + 16];
    snprintf(path, sizeof path, "/results/%s", name);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "kind", "pca");
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "modes", (double)k);
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "n", (double)n);
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "E", (double)E);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "method",
                                 p->method == ELSA_STATS_PCA_GRAM ? "gram" : "covariance");
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "scale_normalise", p->scale_normalise);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "where", p->where[0] ? p->where : "");
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "total_variance", p->total_variance);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "variance_denominator", "n - 1");
    return rc;
}

static int get(elsa_context *ctx, const elsa_store *s, const char *name, const char *ds,
               int64_t size, double *v)
{
    int rank = 0;
    int64_t dims[ELSA_STORE_MAX_RANK];
    int rc = elsa_store_result_dims(ctx, s, name, ds, &rank, dims);
    if (rc)
        return rc;
    int64_t total = 1;
    for (int i = 0; i < rank; i++)
        total *= dims[i];
    if (total != size)
        return elsa_error(ctx, ELSA_EINPUT, "%s: /results/%s/%s has %lld values, expected %lld",
                          elsa_store_path(s), name, ds, (long long)total, (long long)size);
    return elsa_store_result_read(ctx, s, name, ds, v, size);
}

/* The attributes of the PCA result name (at path) that size it: modes k,
 * rows n, edges E (the store's), scale_normalise sn. */
static int pca_result_size(elsa_context *ctx, const elsa_store *s, const char *name,
                           const char *path, double *dk, double *dn, double *dE, double *sn)
{
    char text[ELSA_STATS_WHERE_MAX];
    int rc = elsa_store_attr_get(ctx, s, path, "kind", text, sizeof text);
    if (!rc && strcmp(text, "pca"))
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /results/%s is a '%s' result, not a PCA",
                        elsa_store_path(s), name, text);
    if (!rc)
        rc = elsa_store_attr_get_double(ctx, s, path, "modes", dk);
    if (!rc)
        rc = elsa_store_attr_get_double(ctx, s, path, "n", dn);
    if (!rc)
        rc = elsa_store_attr_get_double(ctx, s, path, "E", dE);
    if (!rc)
        rc = elsa_store_attr_get_double(ctx, s, path, "scale_normalise", sn);
    if (rc)
        return elsa_error_prefix(ctx, "%s: not a PCA result: ", path);
    if ((int32_t)*dE != elsa_store_E(s) || *dn < 2 || *dk < 1)
        return elsa_error(ctx, ELSA_EINPUT, "%s: /results/%s: %g modes of %g rows x %g edges, "
                          "but the store has %d edges", elsa_store_path(s), name, *dk, *dn, *dE,
                          elsa_store_E(s));
    return ELSA_OK;
}

/* The datasets of the PCA result name into p (sized by pca_alloc), its
 * store rows into rows (n doubles). */
static int pca_result_arrays(elsa_context *ctx, const elsa_store *s, const char *name,
                             int has_gram, int has_bending, double *rows, elsa_stats_pca *p)
{
    const int64_t n = p->n, E = p->E, k = p->k;
    int rc = get(ctx, s, name, "mean", E, p->mean);
    if (!rc)
        rc = get(ctx, s, name, "modes", k * E, p->modes);
    if (!rc)
        rc = get(ctx, s, name, "variances", k, p->variances);
    if (!rc)
        rc = get(ctx, s, name, "explained", k, p->explained);
    if (!rc)
        rc = get(ctx, s, name, "cumulative", k, p->cumulative);
    if (!rc)
        rc = get(ctx, s, name, "scores", n * k, p->scores);
    if (!rc)
        rc = get(ctx, s, name, "rows", n, rows);
    if (!rc)
        rc = get(ctx, s, name, "scale", n, p->scale);
    if (!rc)
        rc = get(ctx, s, name, "row_norms2", n, p->row_norms2);
    if (!rc && has_gram)
        rc = get(ctx, s, name, "gram", n * n, p->gram);
    if (!rc && has_bending)
        rc = get(ctx, s, name, "bending_mean", E, p->bending_mean);
    if (!rc && has_bending)
        rc = get(ctx, s, name, "bending_modes", E * k, p->bending_modes);
    return rc;
}

int elsa_stats_pca_read(elsa_context *ctx, const elsa_store *s, const char *name,
                        elsa_stats_pca **out)
{
    char path[ELSA_STORE_STRING_MAX + 16], text[ELSA_STATS_WHERE_MAX];
    snprintf(path, sizeof path, "/results/%s", name);
    if (elsa_store_path_kind(s, path) != 1)
        return elsa_error(ctx, ELSA_EINPUT, "%s: no result '%s' (run 'elsa pca' first)",
                          elsa_store_path(s), name);
    double dk = 0, dn = 0, dE = 0, sn = 0;
    int rc = pca_result_size(ctx, s, name, path, &dk, &dn, &dE, &sn);
    if (rc)
        return rc;
    const int64_t n = (int64_t)dn, E = (int64_t)dE;
    const int32_t k = (int32_t)dk;
    int has_gram = 0, has_bending = 0;
    {
        char p2[ELSA_STORE_STRING_MAX + 32];
        snprintf(p2, sizeof p2, "%s/gram", path);
        has_gram = elsa_store_path_kind(s, p2) == 2;
        snprintf(p2, sizeof p2, "%s/bending_modes", path);
        has_bending = elsa_store_path_kind(s, p2) == 2;
    }
    elsa_stats_pca *p = NULL;
    rc = pca_alloc(ctx, n, (int32_t)E, k, has_gram, has_bending, &p);
    if (rc)
        return rc;
    p->scale_normalise = sn != 0;
    double *rows = elsa_malloc(ctx, (size_t)n, sizeof *rows);
    rc = rows ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        rc = pca_result_arrays(ctx, s, name, has_gram, has_bending, rows, p);
    if (!rc)
        rc = elsa_store_attr_get_double(ctx, s, path, "total_variance", &p->total_variance);
    if (!rc && elsa_store_attr_get(ctx, s, path, "method", text, sizeof text) == ELSA_OK)
        p->method = strcmp(text, "gram") ? ELSA_STATS_PCA_COVARIANCE : ELSA_STATS_PCA_GRAM;
    if (!rc && elsa_store_attr_get(ctx, s, path, "where", p->where, sizeof p->where))
        p->where[0] = '\0';
    elsa_context_clear(ctx);
    for (int64_t i = 0; i < n && !rc; i++) {
        p->rows[i] = (int64_t)rows[i];
        if (p->rows[i] < 0 || p->rows[i] >= elsa_store_N(s))
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: /results/%s/rows: row %lld is not in the "
                            "store (N = %lld)", elsa_store_path(s), name, (long long)p->rows[i],
                            (long long)elsa_store_N(s));
    }
    elsa_free(rows);
    if (!rc) {
        p->mean_scale = 0;
        for (int64_t i = 0; i < n; i++)
            p->mean_scale += p->scale[i] / (double)n;
    }
    if (rc) {
        elsa_stats_pca_free(&p);
        return rc;
    }
    *out = p;
    return ELSA_OK;
}

/* ---- using the model ------------------------------------------------------ */

void elsa_stats_pca_project(const elsa_stats_pca *p, const double *L, int32_t k, double *scores,
                            double *residual)
{
    const int32_t E = p->E;
    double sum = 0;
    if (p->scale_normalise)
        for (int32_t e = 0; e < E; e++)
            sum += L[e];
    const double f = p->scale_normalise ? 1.0 / sum : 1.0;
    double r2 = 0;
    for (int32_t e = 0; e < E; e++) {
        double y = L[e] * f - p->mean[e];
        r2 += y * y;
    }
    double s2 = 0;
    for (int32_t j = 0; j < k; j++) {
        const double *phi = p->modes + (int64_t)j * E;
        double s = 0;
        for (int32_t e = 0; e < E; e++)
            s += phi[e] * (L[e] * f - p->mean[e]);
        scores[j] = s;
        s2 += s * s;
    }
    if (residual)
        *residual = sqrt(r2 > s2 ? r2 - s2 : 0);
}

void elsa_stats_pca_shape(const elsa_stats_pca *p, int32_t k, const double *c, double *L,
                          double *beta)
{
    const int32_t E = p->E;
    for (int32_t e = 0; e < E; e++)
        L[e] = p->mean[e];
    for (int32_t j = 0; j < k; j++) {
        const double *phi = p->modes + (int64_t)j * E;
        for (int32_t e = 0; e < E; e++)
            L[e] += c[j] * phi[e];
    }
    for (int32_t e = 0; e < E; e++)
        L[e] *= p->mean_scale;
    if (!beta)
        return;
    if (!p->bending_mean) {
        for (int32_t e = 0; e < E; e++)
            beta[e] = NAN;
        return;
    }
    for (int32_t e = 0; e < E; e++) {
        if (isnan(p->bending_mean[e])) {
            beta[e] = NAN;
            continue;
        }
        double b = p->bending_mean[e];
        const double *B = p->bending_modes + (int64_t)e * p->k;
        for (int32_t j = 0; j < k; j++)
            b += B[j] * c[j];
        beta[e] = elsa_interp_unwrap(b, 0.0);
    }
}
