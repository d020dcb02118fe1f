/* elsa io: reading and writing mesh files through OpenMesh, strictly.
 *
 * Formats by extension (case-insensitive): .obj, .off (ASCII; [ST][C][N]OFF),
 * .ply (ASCII or binary, either byte order), .stl (ASCII or binary).
 * OpenMesh is lenient (DESIGN.md section 7): it silently drops faces with
 * bad indices, stops at truncation, duplicates vertices at non-manifold edges.
 * These functions check what OpenMesh returns against the file itself and
 * refuse anything doubtful with a one-line ELSA_EINPUT message of the form
 *
 *     "<path>: <element> <index>: <what is wrong>[ (line N)]"
 *
 * e.g. "bad.off: face 12: vertex index 9000 out of range 0..685 (line 700)",
 * "bad.off: vertex 686: file ends after 686 of 1000 vertices".  Face numbers
 * in messages are the file's faces, 0-based, in file order, before any
 * triangulation; vertex numbers are the file's vertices, 0-based (an OBJ
 * index is quoted as written, 1-based).  Whole-file problems read
 * "<path>: header: ..." or "<path>: no faces".
 *
 * Precision.  OpenMesh 9 converts every coordinate to float32 when it reads
 * or writes (measured), so elsa parses the coordinates of OBJ/OFF/PLY itself
 * (exact double, locale-independent) and uses OpenMesh's reading as a
 * cross-check of counts, order and faces; it also writes OBJ/OFF/PLY itself.
 * STL is float32 by format and goes through OpenMesh both ways: its vertices
 * are OpenMesh's merge of equal corners, in order of first appearance.
 *
 * Polygons are read as they are; a face with more than three vertices is an
 * error unless opts->triangulate is set, in which case polygon (v0, v1, ...,
 * vk) becomes the fan (v0, v1, v2), (v0, v2, v3), ... -- the same split for
 * every mesh with the same polygon list.  Vertex order and the vertex order
 * within each face are the file's.
 *
 * Threads: safe to call from several threads with one context each; all
 * OpenMesh calls are serialised by one internal mutex, because OpenMesh's
 * omerr()/omlog() streams (captured during each call) and its reader and
 * writer objects are process-wide.
 */
#ifndef ELSA_IO_MESH_FILE_H
#define ELSA_IO_MESH_FILE_H

#include "mesh/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_mesh_file_read_options {
    int triangulate;     /* split polygons into fans (default 0: refuse them) */
    int keep_defects;    /* return the file's triangles even where they do not
                          * form an oriented manifold -- duplicated faces,
                          * non-manifold edges and vertices, faces wound
                          * against their neighbours -- for the caller to
                          * match or repair (elsa_manifold_alloc); every
                          * other check stays (default 0: refuse them) */
} elsa_mesh_file_read_options;

/* Defaults: triangulate = 0, keep_defects = 0. */
ELSA_API elsa_mesh_file_read_options elsa_mesh_file_read_options_default(void);

typedef struct elsa_mesh_file_read_info {
    int32_t polygons;    /* faces in the file (before triangulation) */
    int32_t triangulated;/* polygons with more than 3 vertices that were split */
} elsa_mesh_file_read_info;

/* Reads the mesh at path into a new elsa_mesh (*out, free with
 * elsa_mesh_free).  opts may be NULL (defaults), info may be NULL.
 * Errors:
 *  ELSA_EUSAGE  unknown extension (named in the message), NULL path or out;
 *  ELSA_EIO     the file cannot be opened or read ("<path>: cannot open:
 *               <strerror>");
 *  ELSA_EINPUT  bad content: empty file, header or syntax errors, counts that
 *               disagree with the header (truncation, extra content), face
 *               indices out of range, NaN/inf coordinates, coordinates
 *               beyond the float range (|x| > FLT_MAX, which OpenMesh reads
 *               as float; refused before OpenMesh sees the file, as are such
 *               values and NaN/inf among the other per-vertex numbers
 *               OpenMesh parses: OFF normals/colours/texture coordinates,
 *               PLY vertex float properties, OBJ vt), no faces, polygons
 *               without opts->triangulate, faces that repeat a vertex,
 *               duplicated faces (same vertex set in any order; both faces
 *               named), zero-length edges (face and both vertices named),
 *               anything OpenMesh reads differently or complains about
 *               (its first line is quoted), and vertices OpenMesh duplicated
 *               at a non-manifold edge or vertex or an orientation flip
 *               (then the message is elsa_topology_alloc's, naming the edge
 *               or vertex) -- these last three only without
 *               opts->keep_defects: with it, OpenMesh's copies of the
 *               vertices of a face it could not add must sit where the
 *               file's vertices of that face are, and its complaints about
 *               such faces are expected;
 *  ELSA_ENOMEM  out of memory.
 * Vertices used by no face are kept (the topology check is the caller's).
 * OBJ: only v and f statements are read (f a, a/t, a//n, a/t/n; negative =
 * relative; forward references allowed); a missing material file is not an
 * error.  ASCII PLY "property float" values are taken as written (parsed as
 * double).  On error *out is untouched and nothing is allocated. */
ELSA_API int elsa_mesh_read(elsa_context *ctx, const char *path,
                            const elsa_mesh_file_read_options *opts, elsa_mesh **out,
                            elsa_mesh_file_read_info *info);

typedef struct elsa_mesh_file_write_options {
    int binary;          /* PLY/STL: binary (default 0: ASCII; OBJ/OFF ignore it).
                          * Binary PLY holds little-endian doubles (bit-exact);
                          * binary STL holds float32. */
    int precision;       /* ASCII significant digits, >= 1 (default 17: the
                          * shortest decimal that reads back as the same
                          * double; values >= 17 all mean that).  ASCII STL is
                          * written by OpenMesh and is float precision. */
} elsa_mesh_file_write_options;

/* Defaults: binary = 0, precision = 17. */
ELSA_API elsa_mesh_file_write_options elsa_mesh_file_write_options_default(void);

/* Writes m to path, format by extension.  The file is written under a
 * temporary name ".<stem>.XXXXXX.<ext>" in the same folder, synced and
 * renamed over path, so a failed write leaves no partial file and an existing
 * file at path intact (its permission bits are kept).  m must pass
 * elsa_mesh_check and have faces.  opts may be NULL.  Errors: ELSA_EUSAGE
 * (unknown extension, precision < 1, invalid mesh, no faces, a mesh OpenMesh
 * cannot hold for STL), ELSA_EINPUT (a coordinate beyond the float range,
 * |x| > FLT_MAX, which elsa_mesh_read refuses; the vertex is named, no file
 * is created), ELSA_EIO (cannot create, write or rename; e.g. the folder
 * does not exist), ELSA_ENOMEM. */
ELSA_API int elsa_mesh_write(elsa_context *ctx, const char *path, const elsa_mesh *m,
                             const elsa_mesh_file_write_options *opts);

/* Whether path has an extension elsa reads/writes as a mesh (1) or not (0). */
ELSA_API int elsa_mesh_file_supported(const char *path);

#ifdef __cplusplus
}
#endif
#endif
