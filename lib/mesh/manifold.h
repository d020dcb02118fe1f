/* elsa mesh: the oriented manifold made from a file's triangles, with the
 * repairs that real mesh sets need, decided once for a whole set.
 *
 * elsa_topology_alloc accepts only a consistently oriented 2-manifold.  Two
 * defects of real sets can be repaired without guessing, and the same
 * repair then applies to every mesh that lists the same triangles:
 *
 *  - Duplicated faces: faces with the same vertex set form a group.  When
 *    one of the group's three edges already has two faces outside the
 *    group, the surface is complete there without it and the whole group is
 *    dropped (a triangle listed with both windings is a two-sided sheet
 *    lying on the surface).  Otherwise one face of the group is kept: the
 *    first whose winding runs against every outside face on its edges, else
 *    the first.  Vertices that only dropped faces used are removed.
 *  - Pinched vertices: the faces at a vertex v are joined into fans across
 *    the edges (v, w) that have exactly two faces; a vertex with k > 1 fans
 *    is pinched and becomes k vertices, one per fan.  The fan holding the
 *    lowest face keeps v; the others get new vertices at v's position.
 *    Vertices are visited in increasing id, each after the splits of the
 *    lower ones (a split turns a shared edge of four faces into two edges of
 *    two, which can join the fans at its other end): an edge where two
 *    sheets cross is resolved by splitting its lower end only.  A split that
 *    would leave one face alone on an edge that had more is not made (the
 *    edge stays non-manifold and is refused).
 *
 * Numbering: the kept source vertices in their order, then the new vertices
 * of the splits in order of (source vertex, fan).  Faces: the kept source
 * faces in their order.  vertex_source and face_source map back.
 */
#ifndef ELSA_MESH_MANIFOLD_H
#define ELSA_MESH_MANIFOLD_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_manifold_options {
    int drop_duplicates; /* drop duplicated faces as above (default 0: refuse them) */
    int split_pinched;   /* split pinched vertices as above (default 0: refuse them) */
} elsa_manifold_options;

/* Defaults: drop_duplicates = 0, split_pinched = 0. */
ELSA_API elsa_manifold_options elsa_manifold_options_default(void);

typedef struct elsa_manifold {
    int32_t source_V, source_F;
    int32_t *source_faces;  /* source_F x 3: the triangles it was made from */
    int32_t V, F;
    int32_t *faces;         /* F x 3, vertex ids 0..V-1 */
    int32_t *vertex_source; /* V: the source vertex each vertex stands for */
    int32_t *face_source;   /* F: the source face each face is (increasing) */
    int32_t duplicated;     /* source faces with the vertex set of an earlier one */
    int32_t dropped;        /* source faces dropped: source_F - F */
    int32_t removed;        /* source vertices removed (used by dropped faces only) */
    int32_t pinched;        /* source vertices split */
    int32_t added;          /* vertices the splits added */
} elsa_manifold;

/* What elsa_manifold_alloc found, also when it refused: the counts of the
 * defects in the source triangles (pinched: after the duplicates are
 * dropped, so that one refusal can name every repair needed). */
typedef struct elsa_manifold_defects {
    int32_t duplicated;
    int32_t pinched;
} elsa_manifold_defects;

/* The manifold made from the F triangles faces (F x 3 vertex ids in
 * [0, V)) into *out (free with elsa_manifold_free), repaired as opts
 * (may be NULL: defaults) allow, and its topology into *topology when that
 * is not NULL (the caller's, elsa_topology_free).  found (may be NULL)
 * receives the defect counts whenever the analysis ran.  Errors:
 *  ELSA_EUSAGE  V < 0, F < 0 or too large, faces NULL with F > 0;
 *  ELSA_EINPUT  an index out of range or a face repeating a vertex
 *               (elsa_topology_alloc's message); duplicated faces or
 *               pinched vertices that opts do not repair, counted and the
 *               first ones named ("14 duplicated faces (face 12585 repeats
 *               face 12580 with the opposite winding, ...) and 5 pinched
 *               vertices (vertex 17443: its 10 faces form 2 fans, ...)");
 *               any other defect, also one left after the repairs
 *               (elsa_topology_alloc's message, which then says what was
 *               repaired);
 *  ELSA_ENOMEM.
 * Nothing is allocated on error. */
ELSA_API int elsa_manifold_alloc(elsa_context *ctx, int32_t V, int32_t F, const int32_t *faces,
                                 const elsa_manifold_options *opts, elsa_manifold **out,
                                 elsa_topology **topology, elsa_manifold_defects *found);

/* A manifold given by its arrays (copied), as a store keeps it: source_V,
 * source_F, source_faces (source_F x 3), V, F, faces (F x 3), vertex_source
 * (V), face_source (F).  Checks that every face is its source face with the
 * vertices mapped (vertex_source[faces[3f+k]] == source_faces[3 face_source[f]
 * + k]), that face_source increases and vertex_source is in range, and
 * recounts the repairs.  Errors: ELSA_EUSAGE bad sizes or NULL arrays,
 * ELSA_EINPUT an inconsistency (named), ELSA_ENOMEM. */
ELSA_API int elsa_manifold_from_arrays(elsa_context *ctx, int32_t source_V, int32_t source_F,
                                       const int32_t *source_faces, int32_t V, int32_t F,
                                       const int32_t *faces, const int32_t *vertex_source,
                                       const int32_t *face_source, elsa_manifold **out);

/* Positions of the manifold from those of a source mesh: X[v] =
 * source_X[vertex_source[v]] (X is m->V x 3, source_X m->source_V x 3). */
ELSA_API void elsa_manifold_positions(const elsa_manifold *m, const double *source_X, double *X);

/* 1 when m changes nothing (no face dropped, no vertex removed or added). */
ELSA_API int elsa_manifold_is_identity(const elsa_manifold *m);

/* Frees *m and sets *m = NULL; NULL-safe. */
ELSA_API void elsa_manifold_free(elsa_manifold **m);

#ifdef __cplusplus
}
#endif
#endif
