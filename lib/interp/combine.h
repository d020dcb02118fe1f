/* elsa interp: weighted combinations of shape points (edge lengths) and of
 * their bending angles, the initial guess for embedding them.
 *
 * Lengths combine linearly: L = sum_k w_k L_k (or, with squared = 1,
 * L = sqrt(sum_k w_k L_k^2), the paper's section-6 remedy for quad-diagonal
 * meshes).  Bending angles live on a circle: each input's angle is first
 * unwrapped to the representative nearest the first input's (so 3.1 and
 * -3.1 average to pi, not 0), then combined with the same weights and
 * wrapped back into (-pi, pi].  Boundary edges (NaN) stay NaN.
 * Weights must sum to 1 (to 1e-9); negative weights extrapolate.
 */
#ifndef ELSA_INTERP_COMBINE_H
#define ELSA_INTERP_COMBINE_H

#include "core/context.h"
#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_combine_info {
    int32_t unwrapped;   /* angle entries moved by 2 pi before averaging */
    int32_t nonpositive; /* combined lengths (or squares) <= 0 */
    int32_t first_nonpositive; /* the first such edge, -1 if none */
} elsa_combine_info;

/* Combines K >= 1 vectors of E entries: L[k] and beta[k] point to the k-th
 * input (beta may be NULL: then beta_out is not written), w has K weights.
 * Lout (E) receives the lengths; a combined length that is not positive is
 * written as its signed value (sqrt of a non-positive square: NaN) and
 * counted in info -- the caller decides to refuse or clamp.
 * Errors: ELSA_EUSAGE when K < 1, or the weights do not sum to 1, or a
 * weight is not finite. */
ELSA_API int elsa_interp_combine(elsa_context *ctx, int32_t E, int K, const double *const *L,
                                 const double *const *beta, const double *w, int squared,
                                 double *Lout, double *beta_out, elsa_combine_info *info);

/* The representative of angle a (radians) nearest to ref: a + 2 pi m. */
ELSA_API double elsa_interp_unwrap(double a, double ref);

/* The vertex-space counterpart of a combination: Xout = sum_k w_k X_k with
 * every X_k (V x 3; k > 0) first rigidly aligned to X_0 (mesh/rigid.h;
 * where no rotation can be fitted the alignment is a translation only).
 * K >= 1 (not checked).  A reference for embedding the combined lengths,
 * and a start for their polish (embed/embedder.h).  Xout: V x 3, may not
 * alias an input.  Errors: ELSA_ENOMEM, ELSA_EINPUT (V < 1 with K > 1,
 * from elsa_rigid_align). */
ELSA_API int elsa_interp_blend_positions(elsa_context *ctx, int32_t V, int K,
                                         const double *const *X, const double *w, double *Xout);

/* The combination of K >= 1 meshes of topology t, positions X[k] (V x 3
 * each): their edge lengths and bending angles combined as by
 * elsa_interp_combine into L (E) and beta (E, NaN on the boundary), with
 * weights w (K, summing to 1; NULL: equal weights 1/K) and squared as
 * there; and, when Xref is non-NULL, the same combination of the positions
 * (V x 3, elsa_interp_blend_positions; may not alias an input), the
 * reference for embedding L.  Errors: ELSA_EUSAGE (the weights, as
 * elsa_interp_combine), ELSA_ENOMEM, elsa_rigid_align's. */
ELSA_API int elsa_interp_combine_meshes(elsa_context *ctx, const elsa_topology *t, int K,
                                        const double *const *X, const double *w, int squared,
                                        double *L, double *beta, double *Xref);

#ifdef __cplusplus
}
#endif
#endif
