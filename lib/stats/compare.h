/* elsa stats: comparing two distance matrices over the same n shapes (e.g.
 * edge-length distances against Procrustes distances).
 *
 * Over the n (n - 1) / 2 pairs i < j:
 *   pearson, spearman   correlation of the two lists of distances (Spearman:
 *                       of their ranks, ties given the mean rank);
 *   mantel              the Mantel test: the correlation (Pearson of the
 *                       values, or of the ranks) against `permutations`
 *                       seeded random relabellings of the rows and columns of
 *                       the second matrix; p = (1 + #{r_perm >= r}) /
 *                       (1 + permutations), one-sided;
 *   nearest agreement   the fraction of rows whose nearest other row is the
 *                       same in both matrices (ties broken by index).
 */
#ifndef ELSA_STATS_COMPARE_H
#define ELSA_STATS_COMPARE_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_stats_comparison {
    int64_t n, pairs;
    double pearson, spearman;
    double mantel_r;          /* the statistic tested (pearson or spearman) */
    double mantel_p;
    int64_t permutations;
    double nearest_agreement; /* in [0, 1] */
    int64_t nearest_same;     /* rows with the same nearest neighbour */
} elsa_stats_comparison;

/* Compares A and B (n x n, symmetric; n >= 3).  rank != 0: the Mantel test
 * on ranks (Spearman), else on values (Pearson).  Errors: ELSA_EUSAGE
 * (n < 3, permutations < 0), ELSA_EINPUT (a non-finite entry), ELSA_ENOMEM. */
ELSA_API int elsa_stats_compare(elsa_context *ctx, int64_t n, const double *A, const double *B,
                                int64_t permutations, uint64_t seed, int rank,
                                elsa_stats_comparison *out);

/* Ranks of x (m values) into r, 1-based, ties averaged.  Errors:
 * ELSA_ENOMEM. */
ELSA_API int elsa_stats_ranks(elsa_context *ctx, int64_t m, const double *x, double *r);

/* Pearson correlation of x and y (m values); NaN when either is constant. */
ELSA_API double elsa_stats_pearson(int64_t m, const double *x, const double *y);

#ifdef __cplusplus
}
#endif
#endif
