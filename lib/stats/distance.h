/* elsa stats: Euclidean distances between length vectors by the Gram trick.
 *
 * With G the centred Gram matrix (stats/data.h),
 *   D_ij = sqrt(G_ii + G_jj - 2 G_ij) = ||x_i - x_j||
 * (centring first keeps the cancellation at the scale of the variation,
 * not of the lengths).  Where D_ij^2 < refine (G_ii + G_jj) -- nearly equal
 * rows, where the difference of squares loses digits -- the distance is
 * recomputed from the two rows directly, so identical rows give exactly 0.
 * With scale_normalise (the paper's Eq. 12) every row is divided by its sum
 * first (elsa_stats_data_options).
 */
#ifndef ELSA_STATS_DISTANCE_H
#define ELSA_STATS_DISTANCE_H

#include "stats/data.h"

#ifdef __cplusplus
extern "C" {
#endif

/* D (n x n, symmetric, zero diagonal) for the data d.  G (n x n) may be
 * given (the centred Gram matrix of d) or NULL (then computed).  *refined
 * (may be NULL) counts the pairs recomputed directly.  Errors: ELSA_EIO
 * (reading d's rows back: elsa_stats_data_gram, elsa_stats_data_read_rows),
 * ELSA_ENOMEM. */
ELSA_API int elsa_stats_distance_matrix(elsa_context *ctx, const elsa_stats_data *d,
                                        const double *G, double *D, int64_t *refined);

/* The k nearest other rows of every row of D (n x n): idx and dist (n x k),
 * nearest first, ties by index.  k <= n - 1 (ELSA_EUSAGE otherwise). */
ELSA_API int elsa_stats_nearest(elsa_context *ctx, int64_t n, const double *D, int32_t k,
                                int64_t *idx, double *dist);

#ifdef __cplusplus
}
#endif
#endif
