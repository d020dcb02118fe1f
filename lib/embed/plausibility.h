/* elsa embed: plausibility of an embedded shape against the meshes it was
 * made from -- the range of their bending angles.
 *
 * A statistical shape (a mean, a walk along a mode, an in-between) is
 * plausible when every edge bends about as its inputs do.  The measure
 * `outside` is the fraction of interior edges whose bending angle lies
 * outside the per-edge range [min, max] of the inputs' angles, widened by a
 * margin (0.3 rad by default, ELSA_OUTSIDE_MARGIN): a crumpled or folded
 * region bends edges far beyond anything the inputs do, while a faithful
 * shape stays within (an input mesh itself has outside 0).
 *
 * Angles live on a circle: each input is measured relative to the first
 * input added (its angle difference wrapped into (-pi, pi]), so a crease
 * near +-pi reading 3.1 in one input and -3.1 in another spans 0.08 rad,
 * not 6.2.  Edges whose angles spread over more than pi across the inputs
 * are still handled consistently (the range is taken around the first
 * input's angle).  Boundary edges have no bending angle and are not
 * counted.
 */
#ifndef ELSA_EMBED_PLAUSIBILITY_H
#define ELSA_EMBED_PLAUSIBILITY_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The default widening of the range, radians. */
#define ELSA_OUTSIDE_MARGIN 0.3

typedef struct elsa_embed_bending_range {
    int32_t E;
    int64_t n;    /* inputs added */
    double *ref;  /* E: the first input's angles (NaN on boundary edges) */
    double *lo;   /* E: min over inputs of wrap(beta - ref), in [-pi, 0] */
    double *hi;   /* E: max over inputs of wrap(beta - ref), in [0, pi] */
} elsa_embed_bending_range;

/* An empty range over E edges into *out, freed with
 * elsa_embed_bending_range_free.  Errors: ELSA_EUSAGE E < 1, ELSA_ENOMEM. */
ELSA_API int elsa_embed_bending_range_alloc(elsa_context *ctx, int32_t E,
                                            elsa_embed_bending_range **out);

/* Frees *r and sets *r = NULL; NULL-safe. */
ELSA_API void elsa_embed_bending_range_free(elsa_embed_bending_range **r);

/* Widens r by one input's bending angles beta (E, NaN on boundary edges).
 * The first input added becomes the reference. */
ELSA_API void elsa_embed_bending_range_add(elsa_embed_bending_range *r, const double *beta);

/* The fraction of r's interior edges (finite reference) whose angle in
 * beta (E) lies outside [lo - margin, hi + margin] around the reference;
 * 0 when r has no input or no interior edge.  outside_edges (may be NULL)
 * receives how many, flags (E, may be NULL) 1 for those edges and 0
 * elsewhere.  A NaN angle on an interior edge counts as outside. */
ELSA_API double elsa_embed_bending_range_outside(const elsa_embed_bending_range *r,
                                                 const double *beta, double margin,
                                                 int32_t *outside_edges, uint8_t *flags);

#ifdef __cplusplus
}
#endif
#endif
