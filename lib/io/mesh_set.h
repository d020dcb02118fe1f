/* elsa io: a set of meshes of one connectivity.
 *
 * K meshes that share one vertex count, face count and face list -- the
 * first mesh's, or a given topology's (a store's template) -- read from
 * files or added one by one.  A mesh that differs is refused with an
 * ELSA_EINPUT message that names it, the reference and what differs:
 *
 *     "<name>: has V <v> F <f>, <ref> has V <v> F <f>: the inputs must share
 *      one connectivity"
 *     "<name>: connectivity differs from <ref> first at face <f>: (a b c)
 *      instead of (a b c)"
 *
 * Prefix elsa_mesh_set_*.  Free a set with elsa_mesh_set_free.
 */
#ifndef ELSA_IO_MESH_SET_H
#define ELSA_IO_MESH_SET_H

#include "io/mesh_file.h"
#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_mesh_set {
    int32_t K;            /* meshes in the set (0..capacity) */
    int32_t capacity;     /* room for this many */
    elsa_mesh **mesh;     /* capacity slots, the first K set: owned by the set */
    const double **X;     /* capacity slots: X[k] = mesh[k]->X (V x 3, borrowed) */
    char **name;          /* capacity slots: the name each mesh was added with
                             (copies, owned by the set) */
    const elsa_topology *ref; /* the reference topology, or NULL (borrowed) */
    char *ref_name;       /* its name in messages, or NULL: name[0] (owned) */
} elsa_mesh_set;

/* An empty set with room for capacity >= 1 meshes (*out; free with
 * elsa_mesh_set_free).  ref (may be NULL) is the topology every mesh must
 * match, kept by reference (it must outlive the set); ref_name (copied; may
 * be NULL) names it in messages, e.g. "the store".  Without ref the first
 * mesh added is the reference.  Errors: ELSA_EUSAGE (capacity < 1, or ref
 * without ref_name), ELSA_ENOMEM. */
ELSA_API int elsa_mesh_set_alloc(elsa_context *ctx, int32_t capacity, const elsa_topology *ref,
                                 const char *ref_name, elsa_mesh_set **out);

/* Adds *m under name (copied) after checking its connectivity against the
 * reference.  Takes ownership of *m in every case: on success it belongs
 * to the set, on error it is freed; *m is set to NULL.  Errors: ELSA_EINPUT
 * (another connectivity, in the words above), ELSA_EUSAGE (the set is full,
 * or NULL arguments), ELSA_ENOMEM. */
ELSA_API int elsa_mesh_set_add(elsa_context *ctx, elsa_mesh_set *set, const char *name,
                               elsa_mesh **m);

/* Reads the K >= 1 mesh files paths[0..K-1] with read options ro (may be
 * NULL: defaults; io/mesh_file.h) in order and checks that they share one
 * connectivity: ref's (may be NULL: the first file's), named ref_name.
 * *out receives the set of K meshes, in the order of paths.  Errors: the
 * first error met -- elsa_mesh_read's for a file that cannot be read
 * (ELSA_EIO "<path>: cannot open: ...", ELSA_EINPUT bad content), ELSA_EINPUT
 * for another connectivity, ELSA_EUSAGE (K < 1, NULL paths) -- with nothing
 * returned; ELSA_ENOMEM. */
ELSA_API int elsa_mesh_set_read(elsa_context *ctx, int32_t K, const char *const *paths,
                                const elsa_mesh_file_read_options *ro, const elsa_topology *ref,
                                const char *ref_name, elsa_mesh_set **out);

/* Frees *s with its meshes and names, sets *s = NULL; NULL-safe. */
ELSA_API void elsa_mesh_set_free(elsa_mesh_set **s);

#ifdef __cplusplus
}
#endif
#endif
