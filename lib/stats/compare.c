/* elsa stats: Spearman, Mantel, nearest-neighbour agreement. */
#include "stats/compare.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "stats/stats_internal.h"

typedef struct keyed {
    double v;
    int64_t i;
} keyed;

static int keyed_cmp(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    if (x->v < y->v)
        return -1;
    if (x->v > y->v)
        return 1;
    return x->i < y->i ? -1 : x->i > y->i;
}

int elsa_stats_ranks(elsa_context *ctx, int64_t m, const double *x, double *r)
{
    keyed *k = elsa_malloc(ctx, (size_t)m, sizeof *k);
    if (!k)
        return ELSA_ENOMEM;
    for (int64_t i = 0; i < m; i++) {
        k[i].v = x[i];
        k[i].i = i;
    }
    qsort(k, (size_t)m, sizeof *k, keyed_cmp);
    for (int64_t a = 0; a < m;) {
        int64_t b = a + 1;
        while (b < m && k[b].v == k[a].v)
            b++;
        double rank = 0.5 * (double)(a + 1 + b); /* mean of a+1 .. b */
        for (int64_t c = a; c < b; c++)
            r[k[c].i] = rank;
        a = b;
    }
    elsa_free(k);
    return ELSA_OK;
}

double elsa_stats_pearson(int64_t m, const double *x, const double *y)
{
    double mx = 0, my = 0;
    for (int64_t i = 0; i < m; i++) {
        mx += x[i];
        my += y[i];
    }
    mx /= (double)m;
    my /= (double)m;
    double sxy = 0, sxx = 0, syy = 0;
    for (int64_t i = 0; i < m; i++) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
    }
    if (!(sxx > 0) || !(syy > 0))
        return NAN;
    return sxy / sqrt(sxx * syy);
}

/* The index of the nearest other row of row i (ties by index). */
static int64_t nearest(int64_t n, const double *D, int64_t i)
{
    int64_t best = -1;
    for (int64_t j = 0; j < n; j++)
        if (j != i && (best < 0 || D[i * n + j] < D[i * n + best]))
            best = j;
    return best;
}

int elsa_stats_compare(elsa_context *ctx, int64_t n, const double *A, const double *B,
                       int64_t permutations, uint64_t seed, int rank, elsa_stats_comparison *out)
{
    if (n < 3 || permutations < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "compare: need n >= 3 shapes (have %lld) and "
                          "permutations >= 0", (long long)n);
    for (int64_t i = 0; i < n * n; i++)
        if (!isfinite(A[i]) || !isfinite(B[i]))
            return elsa_error(ctx, ELSA_EINPUT, "compare: entry (%lld, %lld) is not finite",
                              (long long)(i / n), (long long)(i % n));
    memset(out, 0, sizeof *out);
    const int64_t m = n * (n - 1) / 2;
    double *a = elsa_malloc(ctx, (size_t)m, sizeof *a);
    double *b = elsa_malloc(ctx, (size_t)m, sizeof *b);
    double *ra = elsa_malloc(ctx, (size_t)m, sizeof *ra);
    double *rb = elsa_malloc(ctx, (size_t)m, sizeof *rb);
    double *Bt = elsa_malloc(ctx, (size_t)(n * n), sizeof *Bt);
    double *bp = elsa_malloc(ctx, (size_t)m, sizeof *bp);
    int64_t *perm = elsa_malloc(ctx, (size_t)n, sizeof *perm);
    int rc = a && b && ra && rb && Bt && bp && perm ? ELSA_OK : ELSA_ENOMEM;
    for (int64_t i = 0, p = 0; i < n && !rc; i++)
        for (int64_t j = i + 1; j < n; j++, p++) {
            a[p] = A[i * n + j];
            b[p] = B[i * n + j];
        }
    if (!rc)
        rc = elsa_stats_ranks(ctx, m, a, ra);
    if (!rc)
        rc = elsa_stats_ranks(ctx, m, b, rb);
    if (!rc) {
        out->n = n;
        out->pairs = m;
        out->pearson = elsa_stats_pearson(m, a, b);
        out->spearman = elsa_stats_pearson(m, ra, rb);
        out->mantel_r = rank ? out->spearman : out->pearson;
        out->permutations = permutations;
        /* the matrix whose rows and columns are permuted: B's values or ranks */
        const double *src = rank ? rb : b;
        for (int64_t i = 0, p = 0; i < n; i++) {
            Bt[i * n + i] = 0;
            for (int64_t j = i + 1; j < n; j++, p++)
                Bt[i * n + j] = Bt[j * n + i] = src[p];
        }
        const double *fixed = rank ? ra : a;
        elsa_rng r;
        elsa_rng_seed(&r, seed);
        int64_t ge = 0;
        for (int64_t t = 0; t < permutations; t++) {
            for (int64_t i = 0; i < n; i++)
                perm[i] = i;
            for (int64_t i = n - 1; i > 0; i--) { /* Fisher-Yates */
                int64_t j = (int64_t)(elsa_rng_uniform(&r) * (double)(i + 1));
                if (j > i)
                    j = i;
                int64_t tmp = perm[i];
                perm[i] = perm[j];
                perm[j] = tmp;
            }
            for (int64_t i = 0, p = 0; i < n; i++)
                for (int64_t j = i + 1; j < n; j++, p++)
                    bp[p] = Bt[perm[i] * n + perm[j]];
            double rp = elsa_stats_pearson(m, fixed, bp);
            ge += rp >= out->mantel_r - 1e-12;
        }
        out->mantel_p = (1.0 + (double)ge) / (1.0 + (double)permutations);
        for (int64_t i = 0; i < n; i++)
            out->nearest_same += nearest(n, A, i) == nearest(n, B, i);
        out->nearest_agreement = (double)out->nearest_same / (double)n;
    }
    elsa_free(a);
    elsa_free(b);
    elsa_free(ra);
    elsa_free(rb);
    elsa_free(Bt);
    elsa_free(bp);
    elsa_free(perm);
    return rc;
}
