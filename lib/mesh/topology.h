/* elsa mesh: topology of a triangle mesh, built once from its faces.
 *
 * Conventions (DESIGN.md section 1):
 *  - Edge k = (a, b) with a < b; edges sorted by (a, b).  This order is the
 *    column order of every edge-indexed vector in elsa.
 *  - Side k of face f joins faces[3f+k] -> faces[3f+(k+1)%3]; its edge id is
 *    face_edges[3f+k].  The corner angle at corner k lies opposite side
 *    (k+1)%3.
 *  - edge_faces[2e+0] is the face in which a -> b appears in that order,
 *    edge_faces[2e+1] the face in which b -> a appears; -1 where absent
 *    (boundary edges have exactly one of the two).
 *  - The one-ring of vertex v is w_0, ..., w_{d-1} counter-clockwise, so that
 *    (v, w_i, w_{i+1}) are faces.  Interior vertices: d neighbours and d faces,
 *    cyclic, w_0 the lowest-id neighbour.  Boundary vertices: d neighbours and
 *    d - 1 faces, w_0 and w_{d-1} on the boundary, ring_face[last] = -1.
 *
 * Input must be a consistently oriented 2-manifold (with or without boundary)
 * in which every vertex is used by some face; anything else is refused with a
 * message naming the vertex, edge or faces at fault.
 */
#ifndef ELSA_MESH_TOPOLOGY_H
#define ELSA_MESH_TOPOLOGY_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_topology {
    int32_t V, E, F;
    int32_t *faces;          /* F x 3, a copy of the input */
    int32_t *edges;          /* E x 2, a < b, sorted by (a, b) */
    int32_t *edge_start;     /* V + 1: edges with first vertex a are edge_start[a]..[a+1]-1 */
    int32_t *face_edges;     /* F x 3, edge id of each side */
    int32_t *edge_faces;     /* E x 2, faces with a -> b and with b -> a (-1 if none) */
    int32_t *ring_start;     /* V + 1 offsets into the ring arrays */
    int32_t *ring_vertex;    /* neighbours w_i, CCW */
    int32_t *ring_edge;      /* edge id of (v, w_i) */
    int32_t *ring_face;      /* face (v, w_i, w_{i+1}); -1 after the last boundary neighbour */
    uint8_t *vertex_boundary;/* V, 1 on the boundary */
    int32_t *vertex_component;/* V, component id 0..n_components-1 */
    int32_t n_boundary_edges;
    int32_t n_boundary_vertices;
    int32_t n_boundary_loops;
    int32_t n_components;
    int32_t euler;           /* V - E + F */
    int32_t genus;           /* total genus: (2 C - boundary loops - euler) / 2 */
} elsa_topology;

/* Builds the topology of the F triangles in faces (F x 3 vertex ids in
 * [0, V)).  faces is copied.  *out is set on success; free with
 * elsa_topology_free.  Errors (ELSA_EINPUT, message names the element):
 * index out of range, face repeating a vertex, duplicated faces, an edge with
 * more than two faces, two faces traversing an edge the same way
 * (inconsistent orientation), a pinched (non-manifold) vertex, a vertex used
 * by no face, no faces at all.  ELSA_EUSAGE for V < 0, F < 0, F too large
 * or faces NULL with F > 0.  ELSA_ENOMEM when out of memory. */
ELSA_API int elsa_topology_alloc(elsa_context *ctx, int32_t V, int32_t F, const int32_t *faces,
                                 elsa_topology **out);

/* Frees *t and sets *t = NULL; NULL-safe. */
ELSA_API void elsa_topology_free(elsa_topology **t);

/* The id of edge (a, b) (either order), or -1 when a and b are not adjacent.
 * O(log degree). */
ELSA_API int32_t elsa_topology_edge(const elsa_topology *t, int32_t a, int32_t b);

/* Number of neighbours of v (ring_start[v+1] - ring_start[v]). */
static inline int32_t elsa_topology_degree(const elsa_topology *t, int32_t v)
{
    return t->ring_start[v + 1] - t->ring_start[v];
}

/* 1 when edge e has two faces (interior), 0 on the boundary. */
static inline int elsa_topology_edge_interior(const elsa_topology *t, int32_t e)
{
    return t->edge_faces[2 * e] >= 0 && t->edge_faces[2 * e + 1] >= 0;
}

#ifdef __cplusplus
}
#endif
#endif
