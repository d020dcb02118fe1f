/* elsa mesh: geometry from positions or from edge lengths alone.
 *
 * Sizes: X is V x 3 (row-major), L is E (edge order of the topology),
 * per-face arrays are F or F x 3, per-edge arrays E.
 */
#ifndef ELSA_MESH_GEOMETRY_H
#define ELSA_MESH_GEOMETRY_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Lengths L[e] = |x_b - x_a| of every edge (a, b). */
ELSA_API void elsa_mesh_edge_lengths(const elsa_topology *t, const double *X, double *L);

/* The angle opposite side a of a triangle with side lengths a, b, c, by
 * Kahan's cancellation-free formula (accurate for needle-like triangles).
 * Degenerate or impossible triangles follow Springborn et al.: pi when
 * a >= b + c, 0 when b >= a + c or c >= a + b.  Lengths must be positive. */
ELSA_API double elsa_corner_angle(double a, double b, double c);

/* Area of a triangle from its side lengths (Kahan's stable Heron); 0 for a
 * degenerate or impossible triangle. */
ELSA_API double elsa_triangle_area(double a, double b, double c);

/* Corner angles theta[3f+k] at corner k of every face, from lengths only. */
ELSA_API void elsa_mesh_corner_angles(const elsa_topology *t, const double *L, double *theta);

/* Unit normals N (F x 3, may be NULL) and areas A (F, may be NULL) of every
 * face.  A degenerate face gets a zero normal. */
ELSA_API void elsa_mesh_face_normals(const elsa_topology *t, const double *X, double *N,
                                     double *A);

/* Bending angles beta[e] (DESIGN.md section 1): for interior edge (a, b)
 * with f1 the face running a -> b and f2 the face running b -> a,
 * beta = atan2(dot(n1 x n2, t), dot(n1, n2)), t the unit direction a -> b;
 * in (-pi, pi], 0 on a flat edge, positive where the surface bends away
 * from its normal side (convex).  NaN on boundary edges. */
ELSA_API void elsa_mesh_bending_angles(const elsa_topology *t, const double *X, double *beta);

/* Signed volume enclosed by the faces (divergence theorem; meaningful for
 * closed meshes; positive when normals point outward). */
ELSA_API double elsa_mesh_volume(const elsa_topology *t, const double *X);

/* The edge lengths elsa takes, everywhere (stores, lengths files, targets
 * of the embedder, derived shape points): finite numbers in
 * [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX].  Within it the squares and sums of
 * squares over any edge count stay finite and normal doubles, and an
 * embedding's positions stay inside the float range mesh files hold. */
#define ELSA_LENGTH_MIN 1e-30
#define ELSA_LENGTH_MAX 1e30

/* 1 when l lies in [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX] (so not NaN), else 0. */
static inline int elsa_length_ok(double l)
{
    return l >= ELSA_LENGTH_MIN && l <= ELSA_LENGTH_MAX;
}

/* Checks a length vector: every length in [ELSA_LENGTH_MIN,
 * ELSA_LENGTH_MAX] (elsa_length_ok), every face
 * satisfying the strict triangle inequalities.  Returns ELSA_OK, or
 * ELSA_EINPUT naming the first bad edge or face and by how much it fails
 * (e.g. "face 12 (3 7 9): side 2.5 exceeds the sum of the others 2.4 by
 * 0.1 (4%)").  n_bad (may be NULL) receives the number of bad faces. */
ELSA_API int elsa_mesh_lengths_check(elsa_context *ctx, const elsa_topology *t, const double *L,
                                     int32_t *n_bad);

#ifdef __cplusplus
}
#endif
#endif
