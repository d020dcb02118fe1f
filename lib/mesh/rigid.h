/* elsa mesh: rigid alignment of point sets (Kabsch / Horn).
 *
 * Points are V x 3 row-major.  The rotation R is 3 x 3 row-major with
 * det R = +1 (reflections are never used: a mirror image is a different
 * shape for elsa), and a point x maps to R x + t.
 */
#ifndef ELSA_MESH_RIGID_H
#define ELSA_MESH_RIGID_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The rigid motion (R, t) minimising sum_i w_i |R x_i + t - y_i|^2 over the
 * V points (w may be NULL: all 1).  When no rotation can be found (one
 * point, all points coincident, or the SVD fails) R is the identity and t
 * the translation of the weighted centroids: never an error.  Errors:
 * ELSA_EINPUT if the points are fewer than 1 or the weights do not sum to a
 * positive number. */
ELSA_API int elsa_rigid_fit(elsa_context *ctx, int32_t V, const double *X, const double *Y,
                            const double *w, double R[9], double t[3]);

/* X <- R X + t in place. */
ELSA_API void elsa_rigid_apply(int32_t V, double *X, const double R[9], const double t[3]);

/* Fits and applies in one call: X is moved onto Y.  Returns the RMS distance
 * after alignment in *rms (may be NULL).  Errors: as elsa_rigid_fit
 * (ELSA_EINPUT for V < 1). */
ELSA_API int elsa_rigid_align(elsa_context *ctx, int32_t V, double *X, const double *Y,
                              double *rms);

/* Nearest rotation (polar factor with det +1) of a 3 x 3 matrix A, in R.
 * Errors: ELSA_ENUMERIC when the SVD fails or A is zero (or not finite). */
ELSA_API int elsa_nearest_rotation(elsa_context *ctx, const double A[9], double R[9]);

#ifdef __cplusplus
}
#endif
#endif
