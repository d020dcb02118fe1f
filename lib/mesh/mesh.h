/* elsa mesh: the plain triangle-mesh container shared by every module.
 *
 * Struct of arrays, row-major:
 *   X      V x 3 double, vertex positions (x, y, z of vertex i at X[3i..3i+2])
 *   faces  F x 3 int32,  vertex ids of each triangle, counter-clockwise seen
 *          from outside (the orientation that defines normals and bending).
 */
#ifndef ELSA_MESH_MESH_H
#define ELSA_MESH_MESH_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_mesh {
    int32_t V;       /* number of vertices */
    int32_t F;       /* number of triangles */
    double *X;       /* V x 3 positions, owned */
    int32_t *faces;  /* F x 3 vertex ids, owned */
} elsa_mesh;

/* A mesh with V vertices and F faces, arrays zeroed, into *out, freed by
 * the caller with elsa_mesh_free.  V, F >= 0.  On error (*out untouched)
 * returns ELSA_EUSAGE (V or F negative) or ELSA_ENOMEM. */
ELSA_API int elsa_mesh_alloc(elsa_context *ctx, int32_t V, int32_t F, elsa_mesh **out);

/* A deep copy of m into *out, freed by the caller with elsa_mesh_free.
 * Errors: ELSA_ENOMEM (*out untouched). */
ELSA_API int elsa_mesh_copy(elsa_context *ctx, const elsa_mesh *m, elsa_mesh **out);

/* Frees *m and sets *m = NULL; NULL-safe. */
ELSA_API void elsa_mesh_free(elsa_mesh **m);

/* Checks that every face index lies in [0, V), that no face repeats a vertex
 * and that every coordinate is finite.  On failure returns ELSA_EINPUT with a
 * message naming the face or vertex. */
ELSA_API int elsa_mesh_check(elsa_context *ctx, const elsa_mesh *m);

/* Compares the connectivity of a and b: returns 0 when V, F and the face list
 * are identical, 1 when V or F differ, 2 when a face differs (then the index
 * of the first differing face is stored in *first_face, if non-NULL). */
ELSA_API int elsa_mesh_same_connectivity(const elsa_mesh *a, const elsa_mesh *b,
                                         int32_t *first_face);

#ifdef __cplusplus
}
#endif
#endif
