/* elsa embed: local repair of a stalled dihedral solve.
 *
 * On fine, smooth meshes a noisy initial guess (random errors as large as
 * the true bending angles) can leave the dihedral solve in a local minimum
 * of the closure energy: closure 1e-12..1e-9, a few dozen creases around
 * nearly flat vertices turned the wrong way.  The residual concentrates
 * there.  A repair takes the reconstruction of the stalled angles, smooths
 * its positions around the vertices that carry the residual ("hot": closure
 * energy above hot_fraction of the largest vertex's, grown by rings of
 * neighbours), and gives the smoothed mesh's bending angles on the edges
 * inside that patch as the next guess, the stalled angles elsewhere.  The
 * embedder solves again from it and keeps the result when it is better
 * (elsa_embed_options.repair_rounds).
 */
#ifndef ELSA_EMBED_REPAIR_H
#define ELSA_EMBED_REPAIR_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_embed_repair_options {
    double hot_fraction; /* hot vertices: closure energy above this fraction of
                            the largest (default 1e-4; 1e-2 left a 10k re-embed
                            at 2e-11, 1e-4 reaches 9e-28) */
    int rings;           /* rings of neighbours added around them (3) */
    int smoothing;       /* Laplacian smoothing sweeps of the patch, each
                            moving a vertex half-way to its neighbours' mean
                            (20); the rest of the mesh stays put */
} elsa_embed_repair_options;

/* The documented defaults. */
ELSA_API elsa_embed_repair_options elsa_embed_repair_options_default(void);

/* The repaired guess (E) from the stalled angles beta (E) with corner
 * angles theta (F x 3) and their reconstruction X (V x 3): guess equals
 * beta outside the patch and the smoothed mesh's bending angles on interior
 * edges with both ends in it (boundary edges NaN).  *patch receives the
 * patch's vertex count (0 when the vertex closure energy is at most 1e-24,
 * the dihedral solve's default tolerance: guess = beta).
 * opts may be NULL.  Errors: ELSA_ENOMEM. */
ELSA_API int elsa_embed_repair_guess(elsa_context *ctx, const elsa_topology *t, const double *theta,
                                     const double *beta, const double *X,
                                     const elsa_embed_repair_options *opts, double *guess,
                                     int32_t *patch);

#ifdef __cplusplus
}
#endif
#endif
