/* elsa procrustes: a set of landmark configurations (Dryden & Mardia,
 * "Statistical Shape Analysis", 2nd ed. 2016; R package `shapes`).
 *
 * Conventions of the whole module:
 *  - A configuration is k landmarks in m = 2 or 3 dimensions, a k x m
 *    row-major array (landmark p at X[p m .. p m + m - 1]): the layout of
 *    mesh positions (V x 3), so a mesh's vertices are its landmarks.
 *  - Centring subtracts the mean landmark.  R's `shapes` multiplies by the
 *    (k - 1) x k Helmert sub-matrix H instead; since H^T H = I - 1 1^T / k,
 *    every cross product (H X)^T (H Y) equals X_c^T Y_c, so every distance,
 *    fit and GPA result is the same, without any k x k matrix.
 *  - Rotations act on the right as in R: a fitted configuration is X R
 *    (rows are points), R is m x m row-major.  (mesh/rigid.h uses R x for
 *    column vectors: pass the transpose there.)
 *  - Centroid size S(X) = ||X - 1 xbar^T||_F; pre-shape Z = X_c / S(X).
 *
 * The set keeps its n configurations centred, coordinate-major, in memory:
 * n k m doubles, plus the (n m) x (n m) matrix of cross products X_i^T X_j
 * (one BLAS dsyrk) once distances or GPA need it.  Nothing is k x k.  That
 * matrix is a cache inside the set, filled by the first
 * elsa_procrustes_distance_matrix or elsa_procrustes_gpa_run (which take a
 * non-const set for it) and dropped by elsa_procrustes_set_put: a set must
 * not be shared between threads that call these at the same time.
 */
#ifndef ELSA_PROCRUSTES_SET_H
#define ELSA_PROCRUSTES_SET_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_procrustes_set elsa_procrustes_set;

/* A set for n configurations of k landmarks in m dimensions (n >= 1,
 * k >= 2, m = 2 or 3; ELSA_EUSAGE otherwise) into *out (NULL on error),
 * freed by the caller with elsa_procrustes_set_free.  Rows are then given
 * with elsa_procrustes_set_put.  Errors: ELSA_EUSAGE, ELSA_ENOMEM. */
ELSA_API int elsa_procrustes_set_alloc(elsa_context *ctx, int64_t n, int32_t k, int m,
                                       elsa_procrustes_set **out);

/* Frees *s and sets *s = NULL; NULL-safe. */
ELSA_API void elsa_procrustes_set_free(elsa_procrustes_set **s);

/* Copies configuration i (k x m) into the set, centred.  ELSA_EUSAGE for i
 * out of range; ELSA_EINPUT for a non-finite coordinate or a configuration
 * of zero size (all landmarks coincide), naming landmark or row. */
ELSA_API int elsa_procrustes_set_put(elsa_context *ctx, elsa_procrustes_set *s, int64_t i,
                                     const double *X);

/* The set's n (configurations), k (landmarks) and m (dimensions). */
ELSA_API int64_t elsa_procrustes_set_n(const elsa_procrustes_set *s);
ELSA_API int32_t elsa_procrustes_set_k(const elsa_procrustes_set *s);
ELSA_API int elsa_procrustes_set_m(const elsa_procrustes_set *s);

/* Centroid size of row i (0 when the row was not set). */
ELSA_API double elsa_procrustes_set_size(const elsa_procrustes_set *s, int64_t i);

/* Row i centred, as k x m into out. */
ELSA_API void elsa_procrustes_set_centred(const elsa_procrustes_set *s, int64_t i, double *out);

#ifdef __cplusplus
}
#endif
#endif
