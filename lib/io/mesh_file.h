/* elsa io: reading and writing mesh files through OpenMesh, strictly.
 *
 * Formats by extension (case-insensitive): .obj, .off, .ply (ASCII or binary),
 * .stl (ASCII or binary).  OpenMesh is lenient (DESIGN.md section 7): it
 * silently drops faces with bad indices, stops at truncation, duplicates
 * vertices at non-manifold edges.  These functions check what OpenMesh returns
 * against the file itself and refuse anything doubtful with an ELSA_EINPUT
 * message of the form "<file>: <element> <index>: <what is wrong>".
 *
 * Polygons are read as they are; a face with more than three vertices is an
 * error unless opts->triangulate is set, in which case polygon (v0, v1, ...,
 * vk) becomes the fan (v0, v1, v2), (v0, v2, v3), ... -- the same split for
 * every mesh with the same polygon list.
 */
#ifndef ELSA_IO_MESH_FILE_H
#define ELSA_IO_MESH_FILE_H

#include "mesh/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_read_options {
    int triangulate;     /* split polygons into fans (default 0: refuse them) */
} elsa_read_options;

/* Defaults: triangulate = 0. */
ELSA_API elsa_read_options elsa_read_options_default(void);

typedef struct elsa_read_info {
    int32_t polygons;    /* faces in the file (before triangulation) */
    int32_t triangulated;/* polygons with more than 3 vertices that were split */
} elsa_read_info;

/* Reads the mesh at path into a new elsa_mesh (*out, free with
 * elsa_mesh_free).  opts may be NULL (defaults), info may be NULL.
 * Errors: ELSA_EIO when the file cannot be opened or the extension is unknown
 * (named in the message), ELSA_EINPUT for bad content: unreadable by OpenMesh,
 * counts that disagree with the file's header or lines (truncation, dropped
 * faces, vertices duplicated by OpenMesh at a non-manifold edge or vertex),
 * NaN/inf coordinates, polygons without opts->triangulate, faces that repeat
 * a vertex, duplicated faces (same vertex set), zero-length edges, no faces.
 * On error *out is untouched and nothing is allocated. */
ELSA_API int elsa_mesh_read(elsa_context *ctx, const char *path, const elsa_read_options *opts,
                            elsa_mesh **out, elsa_read_info *info);

typedef struct elsa_write_options {
    int binary;          /* PLY/STL: binary (default 0: ASCII; OBJ/OFF ignore it) */
    int precision;       /* ASCII digits (default 17: exact double round trip) */
} elsa_write_options;

/* Defaults: binary = 0, precision = 17. */
ELSA_API elsa_write_options elsa_write_options_default(void);

/* Writes m to path, format by extension.  The file is written under a
 * temporary name in the same folder and renamed, so a failed write leaves no
 * partial file and an existing file at path intact.  m must pass
 * elsa_mesh_check.  opts may be NULL.  Errors: ELSA_EUSAGE (unknown
 * extension, invalid mesh), ELSA_EIO (cannot write or rename). */
ELSA_API int elsa_mesh_write(elsa_context *ctx, const char *path, const elsa_mesh *m,
                             const elsa_write_options *opts);

/* Whether path has an extension elsa reads/writes as a mesh (1) or not (0). */
ELSA_API int elsa_mesh_file_supported(const char *path);

#ifdef __cplusplus
}
#endif
#endif
