/* elsa stats: distance matrices from the Gram matrix, nearest neighbours. */
#include "stats/distance.h"

#include <math.h>
#include <string.h>

int elsa_stats_distance_matrix(elsa_context *ctx, const elsa_stats_data *d, const double *G,
                               double *D, int64_t *refined)
{
    const int64_t n = elsa_stats_data_n(d);
    const int32_t E = elsa_stats_data_E(d);
    double *own = NULL;
    int rc = ELSA_OK;
    if (!G) {
        own = elsa_malloc(ctx, (size_t)(n * n), sizeof *own);
        if (!own)
            return ELSA_ENOMEM;
        rc = elsa_stats_data_gram(ctx, d, own, NULL);
        G = own;
    }
    const double refine = 1e-6;
    int64_t nref = 0;
    double *a = NULL, *b = NULL;
    for (int64_t i = 0; i < n && !rc; i++) {
        D[i * n + i] = 0;
        for (int64_t j = 0; j < i && !rc; j++) {
            double s = G[i * n + i] + G[j * n + j];
            double d2 = s - 2 * G[i * n + j];
            if (d2 < refine * s) {
                if (!a) {
                    a = elsa_malloc(ctx, (size_t)E, sizeof *a);
                    b = elsa_malloc(ctx, (size_t)E, sizeof *b);
                    if (!a || !b) {
                        rc = ELSA_ENOMEM;
                        break;
                    }
                }
                rc = elsa_stats_data_read_rows(ctx, d, i, 1, a);
                if (!rc)
                    rc = elsa_stats_data_read_rows(ctx, d, j, 1, b);
                d2 = 0;
                for (int32_t e = 0; e < E && !rc; e++)
                    d2 += (a[e] - b[e]) * (a[e] - b[e]);
                nref++;
            }
            D[i * n + j] = D[j * n + i] = sqrt(d2 > 0 ? d2 : 0);
        }
    }
    elsa_free(a);
    elsa_free(b);
    elsa_free(own);
    if (refined)
        *refined = nref;
    return rc;
}

int elsa_stats_nearest(elsa_context *ctx, int64_t n, const double *D, int32_t k, int64_t *idx,
                       double *dist)
{
    if (k < 1 || k > n - 1)
        return elsa_error(ctx, ELSA_EUSAGE, "nearest %d: between 1 and n - 1 = %lld", k,
                          (long long)(n - 1));
    for (int64_t i = 0; i < n; i++) {
        int64_t *id = idx + i * k;
        double *ds = dist + i * k;
        int32_t have = 0;
        for (int64_t j = 0; j < n; j++) {
            if (j == i)
                continue;
            double v = D[i * n + j];
            if (have == k && !(v < ds[k - 1]))
                continue;
            int32_t p = have < k ? have++ : k - 1;
            while (p > 0 && v < ds[p - 1]) {
                ds[p] = ds[p - 1];
                id[p] = id[p - 1];
                p--;
            }
            ds[p] = v;
            id[p] = j;
        }
    }
    return ELSA_OK;
}
