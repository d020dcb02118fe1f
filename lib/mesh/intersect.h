/* elsa mesh: self-intersections of a triangle mesh, the damage measure of
 * an embedding.
 *
 * Which pairs count.  Two distinct faces f, g of one mesh, neither
 * degenerate, intersect when their closed triangles have a common point
 * that their shared corners do not explain:
 *  - sharing no vertex: any common point (touching counts);
 *  - sharing one vertex v: a common point other than v (the side of one
 *    opposite v meets the other face), e.g. two faces of a vertex's fan
 *    folded through each other;
 *  - sharing an edge: a common point off that edge, which happens only when
 *    the four corners are coplanar and the two opposite corners lie
 *    strictly on the same side of the edge (one face folded flat onto its
 *    neighbour); otherwise neighbours meet exactly in their edge.
 * This is the rule of CGAL's Polygon_mesh_processing::self_intersections
 * ("the intersection is not an edge nor a vertex incident to both faces").
 * Vertices are told apart by index: two distinct vertices at the same
 * position are a common point.
 *
 * Degenerate faces (three collinear corners, coincident corners included)
 * have no proper triangle to test: they are counted apart (report
 * degenerate, flag ELSA_INTERSECT_DEGENERATE) and paired with no face.  CGAL
 * likewise tests them against nothing and reports each as a pair (f, f).
 *
 * Every decision is exact: orientation signs from mesh/predicates.h, so
 * configurations that touch exactly (a vertex on a face, two edges crossing,
 * coplanar overlap) are decided as real arithmetic on the given doubles
 * would decide them, independent of rotation or rounding of intermediate
 * results.  Coordinates must be finite and within the predicates' range
 * (0, or magnitudes 2^-200 .. 2^200); anything else is refused.
 *
 * Method: one box per non-degenerate face (floats rounded outwards, so no
 * touching pair is lost), a bounding volume hierarchy over them (the faces
 * sorted along a Morton curve of their box centres, split at the middle of
 * the cell they share: a spatial median split, on index arrays, boxes
 * stored struct-of-arrays), and a traversal of the tree against itself
 * that hands every pair of overlapping face boxes to the exact test for
 * the corners they share.  Cost O(F log F + candidates); candidates are
 * about 6 F on a mesh that does not intersect (the faces around each
 * vertex overlap each other's boxes).  Exactly coplanar neighbours (flat
 * regions) are the one case no filter decides: there each pair takes the
 * exact arithmetic, several times the cost of a pair on a curved surface.
 *
 * Sizes: X is V x 3 row-major; per-face arrays are F.
 */
#ifndef ELSA_MESH_INTERSECT_H
#define ELSA_MESH_INTERSECT_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

/* face_flags bits */
enum {
    ELSA_INTERSECT_PAIR = 1,      /* the face is in an intersecting pair */
    ELSA_INTERSECT_DEGENERATE = 2 /* the face is degenerate (never in a pair) */
};

typedef struct elsa_intersect_report {
    int64_t pairs;        /* intersecting face pairs (each counted once) */
    int32_t faces;        /* faces in at least one such pair */
    int32_t degenerate;   /* degenerate faces (collinear corners), not tested */
    int64_t candidates;   /* face pairs with overlapping boxes, tested exactly */
    double seconds;       /* wall-clock time of the call */
} elsa_intersect_report;

/* Counts the intersecting pairs of faces of X (V x 3, topology t) as the
 * header comment defines them.  face_flags (F, may be NULL) receives per
 * face ELSA_INTERSECT_PAIR, ELSA_INTERSECT_DEGENERATE or 0; report (may be
 * NULL) the counts.  Allocates its buffers for the call (about 120 bytes
 * per face); elsa_intersector keeps them for repeated calls.
 * Errors: ELSA_EUSAGE for NULL t or X; ELSA_EINPUT for a coordinate that is
 * not finite or outside the predicates' range (message names the vertex and
 * coordinate); ELSA_ENOMEM.  On error face_flags and report are unspecified. */
ELSA_API int elsa_mesh_self_intersections(elsa_context *ctx, const elsa_topology *t,
                                          const double *X, uint8_t *face_flags,
                                          elsa_intersect_report *report);

/* The tree, boxes and flags for one topology, reused by every call (the
 * meshes of a set, every frame an embedder produces).  t is borrowed: it
 * must outlive the intersector and not change. */
typedef struct elsa_intersector elsa_intersector;

/* A new intersector for t into *out, freed with elsa_intersector_free.
 * Errors: ELSA_EUSAGE for NULL t or out; ELSA_ENOMEM (*out untouched). */
ELSA_API int elsa_intersector_alloc(elsa_context *ctx, const elsa_topology *t,
                                    elsa_intersector **out);

/* Frees *it and sets *it = NULL; NULL-safe. */
ELSA_API void elsa_intersector_free(elsa_intersector **it);

/* As elsa_mesh_self_intersections for positions X of it's topology; the
 * pairs found stay readable through elsa_intersector_pairs until the next
 * call.  Errors as there (ELSA_ENOMEM only when the pair list outgrows its
 * buffer); after an error the pair list is empty. */
ELSA_API int elsa_intersector_self_intersections(elsa_context *ctx, elsa_intersector *it,
                                                 const double *X, uint8_t *face_flags,
                                                 elsa_intersect_report *report);

/* The intersecting pairs of the last call: *n pairs (n may be NULL) as 2 x n
 * face ids, f < g in each pair, pairs sorted by (f, g).  Owned by it, valid
 * until its next call or free. */
ELSA_API const int32_t *elsa_intersector_pairs(const elsa_intersector *it, int64_t *n);

/* The exact test of one pair of faces f, g (0 <= f, g < F) of X under the
 * rule above, without a tree: 1 when they intersect, 0 when not, or when
 * f == g or either face is degenerate.  Coordinates of their corners must
 * be finite and in the predicates' range (not checked here). */
ELSA_API int elsa_mesh_face_pair_intersect(const elsa_topology *t, const double *X, int32_t f,
                                           int32_t g);

#ifdef __cplusplus
}
#endif
#endif
