/* elsa embed: positions from edge lengths and bending angles (DESIGN.md
 * section 3, after Lipman et al. 2005, in the per-face-frame form of Wang et
 * al. 2012).
 *
 * Each face f gets a frame R_f; in it the triangle is laid out from its
 * lengths (first vertex at the origin, first side along +x, normal +z).
 * Across interior edge e = (a, b), with f1 the face running a -> b and f2
 * the other, R_f2 = R_f1 Rz(phi1) Rx(beta_e) Rz(-phi2), phi1 and phi2 the
 * directions of a -> b in the two layouts.  Two sparse least-squares solves:
 *   1. frames: min sum_e ||G_f2 - G_f1 M_e||^2, one face per component
 *      fixed to I (the three rows of G decouple: one SPD matrix, three
 *      right-hand sides), then each G_f replaced by its nearest rotation.
 *      Solved in the gauge of frames propagated along a breadth-first tree
 *      (exact when the angles close) by conjugate gradients preconditioned
 *      with the dual-graph Laplacian, which the system equals for closing
 *      angles: factored once per topology, a few iterations per solve.
 *      Angles far from closing (a least-squares compromise) make the
 *      preconditioner a poor match; after 25 iterations the system (3F x 3F,
 *      analysed at its first such use) is factorized and solved directly;
 *   2. positions: min sum over face sides |x_b - x_a - R_f d_side|^2, one
 *      vertex per component fixed at the origin (a graph Laplacian, factored
 *      once per topology).
 * The result is in the frame of the fixed face: align it rigidly to a
 * reference afterwards (mesh/rigid.h).
 */
#ifndef ELSA_EMBED_RECONSTRUCT_H
#define ELSA_EMBED_RECONSTRUCT_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_embed_reconstructor elsa_embed_reconstructor;

typedef struct elsa_embed_reconstruct_report {
    double frame_residual;    /* RMS over interior edges of ||G_f2 - G_f1 M||_F */
    int frame_iterations;     /* conjugate-gradient iterations of the frame solve */
    int frame_direct;         /* 1 when they did not suffice and the frame
                                 system was factorized instead */
    double frame_orthogonality; /* max over faces of ||G_f - R_f||_F */
    double position_residual; /* RMS over face sides of the position equations */
    double seconds_frames;
    double seconds_positions;
} elsa_embed_reconstruct_report;

/* Analyses topology t (kept by reference, must outlive r): patterns of both
 * systems; the position Laplacian is factored here once.  *out is freed by
 * the caller with elsa_embed_reconstructor_free.  Errors: ELSA_ENOMEM,
 * ELSA_ENUMERIC (CHOLMOD). */
ELSA_API int elsa_embed_reconstructor_alloc(elsa_context *ctx, const elsa_topology *t,
                                            elsa_embed_reconstructor **out);

/* Frees *r, sets *r = NULL; NULL-safe. */
ELSA_API void elsa_embed_reconstructor_free(elsa_embed_reconstructor **r);

/* Positions X (V x 3) from lengths L (E, positive) and bending angles beta
 * (E; boundary entries ignored).  report may be NULL.  Errors: ELSA_ENUMERIC
 * if a system cannot be solved or a frame degenerates. */
ELSA_API int elsa_embed_reconstruct(elsa_context *ctx, elsa_embed_reconstructor *r, const double *L,
                                    const double *beta, double *X,
                                    elsa_embed_reconstruct_report *report);

#ifdef __cplusplus
}
#endif
#endif
