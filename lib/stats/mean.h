/* elsa stats: the mean shape point of a selection of rows.
 *
 * Lengths average linearly.  Bending angles (the embedder's initial guess)
 * average on the circle: every row's angle is unwrapped to the
 * representative nearest the first selected row's (elsa_interp_unwrap)
 * before the arithmetic mean, which is wrapped back into (-pi, pi] (DESIGN.md
 * section 1), so two shapes reading 3.1 and -3.1 average to pi, not 0.
 * Boundary edges are NaN.
 */
#ifndef ELSA_STATS_MEAN_H
#define ELSA_STATS_MEAN_H

#include "stats/data.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_stats_mean {
    int64_t n;             /* rows averaged */
    int32_t E;
    double *lengths;       /* E: the mean length vector (scaled rows when
                              scale_normalise, then times the mean scale) */
    double *bending;       /* E: the circular mean bending angles */
    int64_t nearest_row;   /* store row whose lengths are nearest the mean */
    double nearest_distance;
    double seconds;
} elsa_stats_mean;

/* The mean of the selected rows of s into *out, freed by the caller with
 * elsa_stats_mean_free.  opts (may be NULL) as for elsa_stats_data_load;
 * with scale_normalise the rows are scaled to sum 1, averaged, and the mean
 * is multiplied by the mean row sum, so it has the average size.  Errors as
 * elsa_stats_data_load (ELSA_EINPUT, ELSA_EIO, the store's read errors,
 * ELSA_ENOMEM), also for the pass over the bending angles. */
ELSA_API int elsa_stats_mean_run(elsa_context *ctx, const elsa_store *s,
                                 const elsa_stats_selection *sel,
                                 const elsa_stats_data_options *opts, elsa_stats_mean **out);

/* Frees *m and sets *m = NULL; NULL-safe. */
ELSA_API void elsa_stats_mean_free(elsa_stats_mean **m);

#ifdef __cplusplus
}
#endif
#endif
