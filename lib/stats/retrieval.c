/* elsa stats: label retrieval by a distance matrix (see retrieval.h). */
#include "stats/retrieval.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct ranked {
    double d;
    int relevant;
} ranked;

static int ranked_cmp(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    return x->d < y->d ? -1 : x->d > y->d;
}

/* Expected precision sum and nearest-row relevance of one query's ranked
 * list r[0..m-1] (sorted by distance), ties as equally likely orders. */
static void score_query(const ranked *r, int64_t m, double *precision_sum, double *nn)
{
    int64_t before = 0, rel_before = 0;
    *precision_sum = 0;
    *nn = 0;
    for (int64_t a = 0; a < m;) {
        int64_t b = a + 1, rel = r[a].relevant;
        while (b < m && r[b].d == r[a].d)
            rel += r[b++].relevant;
        const int64_t g = b - a;
        if (a == 0)
            *nn = (double)rel / (double)g;
        if (rel > 0) {
            const double share = (double)rel / (double)g;
            const double others = g > 1 ? (double)(rel - 1) / (double)(g - 1) : 0;
            for (int64_t k = 1; k <= g; k++)
                *precision_sum += share * ((double)rel_before + 1 + (double)(k - 1) * others) /
                                  (double)(before + k);
        }
        before += g;
        rel_before += rel;
        a = b;
    }
}

static int check_entry(elsa_context *ctx, const double *D, int64_t n, int64_t i, int64_t j)
{
    const double d = D[i * n + j];
    if (!(d >= 0) || isinf(d))
        return elsa_error(ctx, ELSA_EINPUT, "distance matrix entry (%lld, %lld) is %g: "
                          "distances must be finite and not negative", (long long)i,
                          (long long)j, d);
    return ELSA_OK;
}

/* Mean distances of the same-label and the different-label pairs. */
static void pair_means(int64_t n, const double *D, const int32_t *label,
                       elsa_stats_retrieval_scores *o)
{
    double sw = 0, sb = 0;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++) {
            if (label[i] < 0 || label[j] < 0)
                continue;
            if (label[i] == label[j]) {
                sw += D[i * n + j];
                o->within_pairs++;
            } else {
                sb += D[i * n + j];
                o->between_pairs++;
            }
        }
    o->within = o->within_pairs ? sw / (double)o->within_pairs : NAN;
    o->between = o->between_pairs ? sb / (double)o->between_pairs : NAN;
    if (isnan(o->within) || isnan(o->between))
        o->ratio = NAN;
    else if (o->within == 0)
        o->ratio = o->between == 0 ? NAN : INFINITY;
    else
        o->ratio = o->between / o->within;
}

int elsa_stats_retrieval(elsa_context *ctx, int64_t n, const double *D, const int32_t *label,
                         elsa_stats_retrieval_scores *out)
{
    if (n < 2 || !D || !label || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "retrieval: need 2 or more rows, a distance matrix "
                          "and labels");
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = 0; j < n; j++)
            if (i != j && label[i] >= 0 && label[j] >= 0) {
                int rc = check_entry(ctx, D, n, i, j);
                if (rc)
                    return rc;
            }
    elsa_stats_retrieval_scores o;
    memset(&o, 0, sizeof o);
    ranked *r = elsa_malloc(ctx, (size_t)n, sizeof *r);
    int32_t *seen = elsa_malloc(ctx, (size_t)n, sizeof *seen);
    if (!r || !seen) {
        elsa_free(r);
        elsa_free(seen);
        return ELSA_ENOMEM;
    }
    int64_t n_seen = 0;
    double ap_sum = 0, chance_sum = 0;
    for (int64_t i = 0; i < n; i++) {
        if (label[i] < 0)
            continue;
        o.rows++;
        int64_t k = 0;
        while (k < n_seen && seen[k] != label[i])
            k++;
        if (k == n_seen)
            seen[n_seen++] = label[i];
        int64_t m = 0, relevant = 0;
        for (int64_t j = 0; j < n; j++)
            if (j != i && label[j] >= 0) {
                r[m].d = D[i * n + j];
                r[m].relevant = label[j] == label[i];
                relevant += r[m++].relevant;
            }
        if (relevant == 0) {
            o.singletons++;
            continue;
        }
        qsort(r, (size_t)m, sizeof *r, ranked_cmp);
        double psum, nn;
        score_query(r, m, &psum, &nn);
        o.queries++;
        o.nn_same += nn;
        ap_sum += psum / (double)relevant;
        chance_sum += (double)relevant / (double)m;
    }
    o.groups = n_seen;
    o.nn_rate = o.queries ? o.nn_same / (double)o.queries : NAN;
    o.map = o.queries ? ap_sum / (double)o.queries : NAN;
    o.chance = o.queries ? chance_sum / (double)o.queries : NAN;
    pair_means(n, D, label, &o);
    elsa_free(r);
    elsa_free(seen);
    *out = o;
    return ELSA_OK;
}
