/* elsa stats: the standard quality measures of a statistical shape model
 * (Davies, Twining & Taylor, "Statistical Models of Shape", 2008), for a PCA
 * model of edge-length vectors (stats/pca.h), as functions of the number of
 * modes k = 1..kmax:
 *   compactness     C(k) = sum_{j<=k} variance_j / total: the model's
 *                   cumulative field;
 *   generalisation  G(k) = mean_i ||x_i - recon_k(x_i)||: every training
 *                   row left out in turn, a k-mode model built from the
 *                   others, the row reconstructed from its projection.  With
 *                   the centred Gram matrix G of all n rows, the others'
 *                   Gram matrix, the left-out row's inner products with them
 *                   and its norm follow from G alone (with y_i the centred
 *                   rows and r = y_i n / (n - 1) the row against the others'
 *                   mean: z_l = y_l + y_i / (n - 1)), so one (n-1) x (n-1)
 *                   eigenproblem per row and no pass over the data;
 *   specificity     S(k) = mean over samples of the distance from a sample
 *                   m + sum_{j<=k} b_j sqrt(variance_j) phi_j, b_j ~ N(0, 1)
 *                   seeded, to the nearest training row; computed from the
 *                   scores and row norms alone:
 *                   ||y_s - y_i||^2 = ||y_s||^2 - 2 y_s . y_i + ||y_i||^2.
 * Distances are Euclidean in the model's space (scale-normalised lengths
 * when the model is).  Smaller G and S are better.
 */
#ifndef ELSA_STATS_QUALITY_H
#define ELSA_STATS_QUALITY_H

#include "stats/pca.h"

#ifdef __cplusplus
extern "C" {
#endif

/* G(k) for k = 1..kmax into mean[k-1] and sd[k-1] (sd may be NULL),
 * kmax <= min(p->k, n - 2).  Needs the model's Gram matrix.  Cost
 * O(n^4) in the worst case (n eigenproblems of size n - 1).  Errors:
 * ELSA_EUSAGE kmax out of range (or n < 3) or no Gram matrix (not kept at
 * fit time: keep_gram, n > 4096 by default); ELSA_ENUMERIC (the
 * eigensolver); ELSA_ENOMEM. */
ELSA_API int elsa_stats_generalisation(elsa_context *ctx, const elsa_stats_pca *p, int32_t kmax,
                                       double *mean, double *sd);

/* S(k) for k = 1..kmax (<= p->k) from `samples` seeded samples (the same
 * samples for every k: their first k coefficients) into mean[k-1] and
 * sd[k-1] (sd may be NULL).  Errors: ELSA_EUSAGE kmax out of range or
 * samples < 1, ELSA_ENOMEM. */
ELSA_API int elsa_stats_specificity(elsa_context *ctx, const elsa_stats_pca *p, int32_t kmax,
                                    int64_t samples, uint64_t seed, double *mean, double *sd);

#ifdef __cplusplus
}
#endif
#endif
