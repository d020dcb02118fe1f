/* elsa stats: compactness, generalisation (leave-one-out by the Gram trick),
 * specificity. */
#include "stats/quality.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "core/rng.h"
#include "stats/stats_internal.h"

/* ---- generalisation --------------------------------------------------------- */

int elsa_stats_generalisation(elsa_context *ctx, const elsa_stats_pca *p, int32_t kmax,
                              double *mean, double *sd)
{
    const int64_t n = p->n;
    if (!p->gram)
        return elsa_error(ctx, ELSA_EUSAGE, "generalisation: the model keeps no Gram matrix "
                          "(%lld rows; kept up to 4096)", (long long)n);
    if (n < 3 || kmax < 1 || kmax > p->k || kmax > n - 2)
        return elsa_error(ctx, ELSA_EUSAGE, "generalisation: %d mode%s of a %lld-row model "
                          "(1 .. min(%d, n - 2))", kmax, kmax == 1 ? "" : "s", (long long)n, p->k);
    const int64_t m = n - 1;
    const double *G = p->gram, f = 1.0 / (double)(n - 1);
    double *H = elsa_malloc(ctx, (size_t)(m * m), sizeof *H);
    double *U = elsa_malloc(ctx, (size_t)(m * kmax), sizeof *U);
    double *w = elsa_malloc(ctx, (size_t)m, sizeof *w);
    double *q = elsa_malloc(ctx, (size_t)m, sizeof *q);
    double *sum = elsa_malloc(ctx, (size_t)kmax, sizeof *sum);
    double *sum2 = elsa_malloc(ctx, (size_t)kmax, sizeof *sum2);
    lapack_int *isuppz = elsa_malloc(ctx, 2 * (size_t)kmax, sizeof *isuppz);
    int rc = H && U && w && q && sum && sum2 && isuppz ? ELSA_OK : ELSA_ENOMEM;
    for (int64_t i = 0; i < n && !rc; i++) {
        const double gii = G[i * n + i];
        /* the others' Gram matrix H and the inner products q of r with them */
        for (int64_t a = 0, la = 0; a < n; a++) {
            if (a == i)
                continue;
            for (int64_t b = 0, lb = 0; b <= a; b++) {
                if (b == i)
                    continue;
                H[la * m + lb] = G[a * n + b] + (G[a * n + i] + G[b * n + i]) * f + gii * f * f;
                lb++;
            }
            q[la] = (double)n * f * (G[i * n + a] + gii * f);
            la++;
        }
        lapack_int found = 0;
        lapack_int info = LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'L', (lapack_int)m, H,
                                         (lapack_int)m, 0, 0, (lapack_int)(m - kmax + 1),
                                         (lapack_int)m, 0, &found, w, U, kmax, isuppz);
        if (info != 0 || found != kmax) {
            rc = elsa_error(ctx, ELSA_ENUMERIC, "generalisation: dsyevr failed leaving out row "
                            "%lld (info %d)", (long long)i, (int)info);
            break;
        }
        double r2 = (double)n * f * (double)n * f * gii, acc = 0;
        for (int32_t k = 0; k < kmax; k++) {
            int32_t col = kmax - 1 - k; /* ascending order: the largest last */
            double lam = w[col];
            double c = 0;
            if (lam > ELSA_STATS_PCA_RANK_TOL * w[kmax - 1] && lam > 0) {
                for (int64_t l = 0; l < m; l++)
                    c += U[l * kmax + col] * q[l];
                c /= sqrt(lam);
            }
            acc += c * c;
            double e = sqrt(r2 > acc ? r2 - acc : 0);
            sum[k] += e;
            sum2[k] += e * e;
        }
    }
    for (int32_t k = 0; k < kmax && !rc; k++) {
        mean[k] = sum[k] / (double)n;
        if (sd) {
            double v = (sum2[k] - sum[k] * sum[k] / (double)n) / (double)(n - 1);
            sd[k] = sqrt(v > 0 ? v : 0);
        }
    }
    elsa_free(H);
    elsa_free(U);
    elsa_free(w);
    elsa_free(q);
    elsa_free(sum);
    elsa_free(sum2);
    elsa_free(isuppz);
    return rc;
}

/* ---- specificity -------------------------------------------------------------- */

int elsa_stats_specificity(elsa_context *ctx, const elsa_stats_pca *p, int32_t kmax,
                           int64_t samples, uint64_t seed, double *mean, double *sd)
{
    if (kmax < 1 || kmax > p->k)
        return elsa_error(ctx, ELSA_EUSAGE, "specificity: %d mode%s of a %d-mode model", kmax,
                          kmax == 1 ? "" : "s", p->k);
    if (samples < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "specificity: need at least one sample");
    const int64_t n = p->n;
    const int32_t K = p->k;
    double *c = elsa_malloc(ctx, (size_t)kmax, sizeof *c);
    double *dot = elsa_malloc(ctx, (size_t)n, sizeof *dot);
    double *sum = elsa_malloc(ctx, (size_t)kmax, sizeof *sum);
    double *sum2 = elsa_malloc(ctx, (size_t)kmax, sizeof *sum2);
    if (!c || !dot || !sum || !sum2) {
        elsa_free(c);
        elsa_free(dot);
        elsa_free(sum);
        elsa_free(sum2);
        return ELSA_ENOMEM;
    }
    elsa_rng r;
    elsa_rng_seed(&r, seed);
    for (int64_t t = 0; t < samples; t++) {
        for (int32_t j = 0; j < kmax; j++)
            c[j] = elsa_rng_normal(&r) * sqrt(p->variances[j]);
        memset(dot, 0, sizeof(double) * (size_t)n);
        double ys2 = 0;
        for (int32_t k = 0; k < kmax; k++) {
            ys2 += c[k] * c[k];
            double best = INFINITY;
            for (int64_t i = 0; i < n; i++) {
                dot[i] += c[k] * p->scores[i * K + k];
                double d2 = ys2 - 2 * dot[i] + p->row_norms2[i];
                if (d2 < best)
                    best = d2;
            }
            double dist = sqrt(best > 0 ? best : 0);
            sum[k] += dist;
            sum2[k] += dist * dist;
        }
    }
    for (int32_t k = 0; k < kmax; k++) {
        mean[k] = sum[k] / (double)samples;
        if (sd) {
            double v = samples > 1 ? (sum2[k] - sum[k] * sum[k] / (double)samples) /
                                         (double)(samples - 1)
                                   : 0;
            sd[k] = sqrt(v > 0 ? v : 0);
        }
    }
    elsa_free(c);
    elsa_free(dot);
    elsa_free(sum);
    elsa_free(sum2);
    return ELSA_OK;
}
