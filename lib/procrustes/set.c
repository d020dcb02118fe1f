/* elsa procrustes: the configuration set, its cross products and the small
 * dense kernels shared by the module. */
#include "procrustes/procrustes_internal.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <string.h>

int elsa_procrustes_set_alloc(elsa_context *ctx, int64_t n, int32_t k, int m,
                              elsa_procrustes_set **out)
{
    *out = NULL;
    if (n < 1 || k < 2 || (m != 2 && m != 3))
        return elsa_error(ctx, ELSA_EUSAGE,
                          "procrustes set: need n >= 1 shapes of k >= 2 landmarks in 2 or 3 "
                          "dimensions (got n %lld, k %d, m %d)",
                          (long long)n, (int)k, m);
    elsa_procrustes_set *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return ELSA_ENOMEM;
    s->n = n;
    s->k = k;
    s->m = m;
    s->data = elsa_malloc(ctx, (size_t)n * (size_t)m, (size_t)k * sizeof(double));
    s->centroid = s->data ? elsa_malloc(ctx, (size_t)n * (size_t)m, sizeof(double)) : NULL;
    s->size = s->centroid ? elsa_malloc(ctx, (size_t)n, sizeof(double)) : NULL;
    s->filled = s->size ? elsa_malloc(ctx, (size_t)n, 1) : NULL;
    if (!s->filled) {
        elsa_procrustes_set_free(&s);
        return ELSA_ENOMEM;
    }
    *out = s;
    return ELSA_OK;
}

void elsa_procrustes_set_free(elsa_procrustes_set **ps)
{
    if (!ps || !*ps)
        return;
    elsa_procrustes_set *s = *ps;
    elsa_free(s->data);
    elsa_free(s->centroid);
    elsa_free(s->size);
    elsa_free(s->filled);
    elsa_free(s->gram);
    elsa_free(s);
    *ps = NULL;
}

int elsa_procrustes_set_put(elsa_context *ctx, elsa_procrustes_set *s, int64_t i,
                            const double *X)
{
    if (i < 0 || i >= s->n)
        return elsa_error(ctx, ELSA_EUSAGE, "procrustes set: row %lld out of range 0..%lld",
                          (long long)i, (long long)s->n - 1);
    const int m = s->m;
    const int32_t k = s->k;
    double c[3] = {0, 0, 0};
    for (int32_t p = 0; p < k; p++)
        for (int a = 0; a < m; a++) {
            double x = X[(int64_t)p * m + a];
            if (!isfinite(x))
                return elsa_error(ctx, ELSA_EINPUT, "row %lld: landmark %d: non-finite coordinate",
                                  (long long)i, (int)p);
            c[a] += x;
        }
    double *D = s->data + (size_t)i * (size_t)m * (size_t)k, ss = 0;
    for (int a = 0; a < m; a++) {
        c[a] /= k;
        double *row = D + (size_t)a * (size_t)k;
        for (int32_t p = 0; p < k; p++) {
            row[p] = X[(int64_t)p * m + a] - c[a];
            ss += row[p] * row[p];
        }
        s->centroid[i * m + a] = c[a];
    }
    if (!(ss > 0))
        return elsa_error(ctx, ELSA_EINPUT,
                          "row %lld: all landmarks coincide (centroid size 0): no shape",
                          (long long)i);
    s->size[i] = sqrt(ss);
    s->filled[i] = 1;
    elsa_free(s->gram); /* the data changed */
    s->gram = NULL;
    return ELSA_OK;
}

int64_t elsa_procrustes_set_n(const elsa_procrustes_set *s) { return s->n; }
int32_t elsa_procrustes_set_k(const elsa_procrustes_set *s) { return s->k; }
int elsa_procrustes_set_m(const elsa_procrustes_set *s) { return s->m; }

double elsa_procrustes_set_size(const elsa_procrustes_set *s, int64_t i)
{
    return i >= 0 && i < s->n && s->filled[i] ? s->size[i] : 0.0;
}

void elsa_procrustes_set_centred(const elsa_procrustes_set *s, int64_t i, double *out)
{
    const int m = s->m;
    const int32_t k = s->k;
    const double *D = s->data + (size_t)i * (size_t)m * (size_t)k;
    for (int32_t p = 0; p < k; p++)
        for (int a = 0; a < m; a++)
            out[(int64_t)p * m + a] = D[(size_t)a * (size_t)k + (size_t)p];
}

int elsa_procrustes_set_gram(elsa_context *ctx, elsa_procrustes_set *s)
{
    for (int64_t i = 0; i < s->n; i++)
        if (!s->filled[i])
            return elsa_error(ctx, ELSA_EUSAGE, "procrustes set: row %lld was not given",
                              (long long)i);
    if (s->gram)
        return ELSA_OK;
    const int64_t nm = s->n * s->m;
    double *G = elsa_malloc(ctx, (size_t)nm, (size_t)nm * sizeof(double));
    if (!G)
        return ELSA_ENOMEM;
    cblas_dsyrk(CblasRowMajor, CblasUpper, CblasNoTrans, (int)nm, (int)s->k, 1.0,
                s->data, (int)s->k, 0.0, G, (int)nm);
    for (int64_t r = 0; r < nm; r++)
        for (int64_t c = 0; c < r; c++)
            G[r * nm + c] = G[c * nm + r];
    s->gram = G;
    return ELSA_OK;
}

/* ---- m x m kernels ------------------------------------------------------ */

double elsa_procrustes_det(int m, const double *A)
{
    if (m == 2)
        return A[0] * A[3] - A[1] * A[2];
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

void elsa_procrustes_mul(int m, const double *A, const double *B, double *C)
{
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double t = 0;
            for (int c = 0; c < m; c++)
                t += A[i * m + c] * B[c * m + j];
            C[i * m + j] = t;
        }
}

void elsa_procrustes_tmul(int m, const double *A, const double *B, double *C)
{
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double t = 0;
            for (int c = 0; c < m; c++)
                t += A[c * m + i] * B[c * m + j];
            C[i * m + j] = t;
        }
}

/* SVD M = U diag(sv) VT of an m x m matrix (LAPACK dgesvd, row-major). */
static int svd_small(elsa_context *ctx, int m, const double *M, double *sv, double *U, double *VT)
{
    double a[9], superb[3];
    for (int i = 0; i < m * m; i++) {
        if (!isfinite(M[i]))
            return elsa_error(ctx, ELSA_ENUMERIC, "procrustes: non-finite cross product");
        a[i] = M[i];
    }
    lapack_int info =
        LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', m, m, a, m, sv, U, m, VT, m, superb);
    if (info != 0)
        return elsa_error(ctx, ELSA_ENUMERIC, "procrustes: SVD failed (LAPACK info %d)",
                          (int)info);
    return ELSA_OK;
}

int elsa_procrustes_sv_sum(elsa_context *ctx, int m, const double *M, int reflect, double *sum)
{
    double sv[3], U[9], VT[9];
    int rc = svd_small(ctx, m, M, sv, U, VT);
    if (rc)
        return rc;
    double t = 0;
    for (int i = 0; i < m - 1; i++)
        t += sv[i];
    t += (!reflect && elsa_procrustes_det(m, M) < 0) ? -sv[m - 1] : sv[m - 1];
    *sum = t;
    return ELSA_OK;
}

int elsa_procrustes_rotation_fit(elsa_context *ctx, int m, const double *M, int reflect,
                                 double *R)
{
    double sv[3], U[9], VT[9];
    int rc = svd_small(ctx, m, M, sv, U, VT);
    if (rc)
        return rc;
    double e = 1;
    if (!reflect && elsa_procrustes_det(m, U) * elsa_procrustes_det(m, VT) < 0)
        e = -1;
    /* R = V diag(1, .., e) U^T: R[i][j] = sum_c VT[c][i] U[j][c] f_c. */
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double t = 0;
            for (int c = 0; c < m; c++)
                t += VT[c * m + i] * U[j * m + c] * (c == m - 1 ? e : 1.0);
            R[i * m + j] = t;
        }
    return ELSA_OK;
}
