/* elsa store: a shape space in one HDF5 file (DESIGN.md section 5, format
 * version 1).
 *
 * Layout (README in this folder has the full table, h5dump and h5py):
 *   /                   attrs format = "elsa-shape-space", format_version = 1,
 *                       elsa_version
 *   /topology/faces     int32 [F,3]   the template's triangles
 *   /topology/edges     int32 [E,2]   edge k = (a, b), a < b, sorted: the
 *                                      column order of every [N,E] dataset
 *   /topology/source/   only in a store whose topology was repaired on
 *                       import (mesh/manifold.h): attrs V (the file's
 *                       vertex count), dropped_faces, removed_vertices,
 *                       pinched_vertices, added_vertices;
 *     faces             int32 [F0,3]  the template file's triangles
 *     vertex            int32 [V]     the file vertex of each store vertex
 *     face              int32 [F]     the source face of each store face
 *   /shapes/names       string [N]    unique row names (file name without
 *                                      extension on import)
 *   /shapes/lengths     float64 [N,E] edge lengths
 *   /shapes/bending     float64 [N,E] bending angles, NaN on boundary edges
 *   /shapes/positions   float64 [N,V,3] vertex positions as imported
 *   /shapes/labels/<k>  string [N]    one label per row ("" when unset)
 *   /provenance         attrs of the creating write; /provenance/inputs
 *                       string [N] the source of every row; one group
 *                       /provenance/update_NNN per later update
 *   /results/<name>/    analysis results: float64 datasets + attrs
 * All matrices are row-major, one row per shape, chunked by rows, and every
 * dataset carries Fletcher-32 checksums.  The shape matrices (lengths,
 * bending, positions) and results are by default stored as plain bytes
 * under the checksum; only with the deflate option > 0 are they also
 * filtered with shuffle + deflate at that level.  The topology, names,
 * sources and labels are always deflated (level max(deflate, 1)) and
 * shuffled.  Strings are fixed-length (ELSA_STORE_STRING_MAX bytes,
 * NUL-padded UTF-8) so that every byte of a store sits under a checksum.
 * File-format objects are those of HDF5 1.10 ("latest" for 1.10:
 * checksummed metadata).
 *
 * Atomicity: nothing is ever modified in place.
 *  - elsa_store_create builds the store under a temporary name in the
 *    target's folder (".<name>.elsa-tmp.<pid>.<n>"); elsa_store_commit
 *    flushes, fsyncs and renames it over the target.
 *  - elsa_store_open(..., ELSA_STORE_UPDATE) copies the committed file to
 *    such a temporary name (copy-on-write) and modifies the copy; commit
 *    fsyncs it and renames it over the original in one rename(2).
 * A process killed at any moment therefore leaves the store exactly as it
 * was before the update, or exactly as committed; readers that have the old
 * file open keep reading the old rows.  An update costs one copy of the file.
 * Concurrent updaters are excluded by an OFD lock on the original (a second
 * one is refused, not queued).  Temporary files left by a killed process
 * are removed by the next create/update of the same store (each writer
 * holds an OFD lock on its own temporary file, so a live one is never
 * taken for a dead one).
 * A write that fails for lack of space leaves the temporary file removed
 * and an ELSA_EIO naming the system's reason; HDF5 1.10 itself may then
 * crash in its atexit clean-up of the file whose close failed, so a
 * program that must survive a full disk calls H5dont_atexit() before any
 * HDF5 call, as the elsa program does.
 *
 * Reading never loads the N x E matrix: rows, blocks of rows and single
 * columns are read through HDF5 hyperslabs.  Opening validates the format,
 * the version (a newer one is refused), every dataset's type and shape
 * against N, V, E, F, and rebuilds the topology from the faces, comparing
 * its edge list with /topology/edges.  HDF5's own error printing is switched
 * off inside every call and its failures become ELSA_EINPUT/ELSA_EIO
 * messages "<file>: <dataset>: <what>".
 *
 * Rows are numbered 0..N-1 as int64_t.  A store handle is not thread-safe
 * (HDF5 here is the serial build); use one handle per thread at most.  Some
 * functions taking a const elsa_store * still change the handle's hidden
 * state (elsa_store_row_index fills a name cache, elsa_store_stripes_alloc
 * flushes a writable file), so even read-only calls must not share a handle
 * across threads.
 *
 * Store handles and output pointers must not be NULL (not checked) unless
 * a function says otherwise.
 */
#ifndef ELSA_STORE_STORE_H
#define ELSA_STORE_STORE_H

#include "mesh/mesh.h"
#include "mesh/topology.h"
#include "mesh/manifold.h"
#include "io/mesh_file.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ELSA_STORE_FORMAT "elsa-shape-space"
#define ELSA_STORE_FORMAT_VERSION 1
/* Bytes of a stored string including its terminating NUL: names, labels and
 * keys are at most ELSA_STORE_STRING_MAX - 1 bytes long. */
#define ELSA_STORE_STRING_MAX 256
/* Bytes of a stored source path (/provenance/inputs), NUL included. */
#define ELSA_STORE_SOURCE_MAX 1024
/* Largest rank of a result dataset. */
#define ELSA_STORE_MAX_RANK 4

typedef struct elsa_store elsa_store;

/* The per-row matrices. */
typedef enum elsa_store_matrix {
    ELSA_STORE_LENGTHS = 0,   /* [N,E] */
    ELSA_STORE_BENDING = 1,   /* [N,E], NaN on boundary edges */
    ELSA_STORE_POSITIONS = 2  /* [N,V,3], a row is 3V doubles */
} elsa_store_matrix;

typedef enum elsa_store_mode {
    ELSA_STORE_READ = 0,   /* read-only */
    ELSA_STORE_UPDATE = 1  /* copy-on-write: changes become visible at commit */
} elsa_store_mode;

typedef struct elsa_store_options {
    int deflate;     /* zlib level 0-9 for the shape matrices (default 0: off;
                        float64 shapes compress only to ~86%) */
    int chunk_rows;  /* rows per chunk of the shape matrices (default 1) */
    int overwrite;   /* create: replace an existing file at commit (default 0:
                        refuse with ELSA_EUSAGE when path exists) */
} elsa_store_options;

/* The documented defaults: deflate 0, chunk_rows 1, overwrite 0. */
ELSA_API elsa_store_options elsa_store_options_default(void);

/* 1 when the file at path starts with the HDF5 signature (at offset 0 or at
 * a power-of-two user-block offset), 0 otherwise (also when unreadable).
 * Cheap: reads a few bytes; says nothing about whether it is a store. */
ELSA_API int elsa_store_probe(const char *path);

/* 1 when text may be stored as a row name (name != 0: non-empty, valid
 * UTF-8 without control characters U+0000..U+001F and U+007F, shorter than
 * ELSA_STORE_STRING_MAX) or as a label value (name == 0: valid UTF-8,
 * shorter than ELSA_STORE_STRING_MAX); else 0. */
ELSA_API int elsa_store_text_valid(const char *text, int name);

/* ---- creating, opening, committing ------------------------------------ */

/* Starts a new store for topology t (copied) under a temporary name beside
 * path; nothing appears at path before elsa_store_commit.  *out is freed by
 * elsa_store_commit or elsa_store_close.  opts may be NULL.
 * Errors: ELSA_EUSAGE (path exists and !opts->overwrite, path names a
 * folder, bad options, t NULL or without faces), ELSA_EINPUT (copying t:
 * elsa_topology_alloc), ELSA_EIO (cannot create the temporary file or the
 * HDF5 layout), ELSA_ENOMEM. */
ELSA_API int elsa_store_create(elsa_context *ctx, const char *path, const elsa_topology *t,
                               const elsa_store_options *opts, elsa_store **out);

/* Opens the store at path into *out (close with elsa_store_close, or
 * elsa_store_commit after an update).  ELSA_STORE_READ opens it read-only;
 * ELSA_STORE_UPDATE copies it to a temporary file and opens the copy
 * read-write (see Atomicity above; opts->deflate/chunk_rows then only apply
 * to datasets created by this update; opts may be NULL).  Errors, all naming
 * the file: ELSA_EUSAGE an unknown mode or bad options; ELSA_EIO cannot
 * open or copy, another process is updating it; ELSA_EINPUT path is a
 * folder, not an HDF5 file, an HDF5 file that is not an elsa store, a
 * newer format version, a truncated or corrupted store, inconsistent
 * datasets; ELSA_ENOMEM. */
ELSA_API int elsa_store_open(elsa_context *ctx, const char *path, elsa_store_mode mode,
                             const elsa_store_options *opts, elsa_store **out);

/* Publishes a created or updated store: extends every label to N rows,
 * writes the provenance of this session (time, elsa_version, operation,
 * rows before and after, plus what elsa_store_provenance_set gave), closes
 * the file, fsyncs it, renames it over path and fsyncs the folder.  *s is
 * freed and set to NULL whatever happens; on failure the temporary file is
 * removed and path is left as it was (except when only the final fsync of
 * the folder fails: the store is then already renamed into place).
 * Errors: ELSA_EUSAGE (s or *s NULL, a read-only store, a new store with
 * 0 rows, a file that appeared at path meanwhile when creating without
 * overwrite), ELSA_EIO (an earlier write to this store failed, writing the
 * labels or provenance, closing, fsync, rename), ELSA_EINPUT (the label
 * group cannot be listed). */
ELSA_API int elsa_store_commit(elsa_context *ctx, elsa_store **s);

/* Closes *s and sets *s = NULL; NULL-safe.  An uncommitted create or update
 * is discarded (its temporary file is removed). */
ELSA_API void elsa_store_close(elsa_store **s);

/* Temporary files of writers that died (".<name>.elsa-tmp.<pid>.*" beside
 * path whose process is gone, or that no process holds locked for more than
 * a minute): the next create or update of the store removes them, and
 * elsa_store_stale_removed says how many it removed.  This function only
 * counts them: it returns how many there are, their size in *bytes (may be
 * NULL) and the first one's file name in first (may be NULL). */
ELSA_API int64_t elsa_store_stale_temporaries(const char *path, int64_t *bytes, char *first,
                                             size_t first_size);
/* How many stale temporary files the create or update that made s removed. */
ELSA_API int64_t elsa_store_stale_removed(const elsa_store *s);

/* ---- sizes ------------------------------------------------------------- */

/* Sizes of the store: N rows (shapes), V vertices, E edges, F faces. */
ELSA_API int64_t elsa_store_N(const elsa_store *s); /* rows (shapes) */
ELSA_API int32_t elsa_store_V(const elsa_store *s);
ELSA_API int32_t elsa_store_E(const elsa_store *s);
ELSA_API int32_t elsa_store_F(const elsa_store *s);
/* The template topology, rebuilt from /topology/faces (owned by s). */
ELSA_API const elsa_topology *elsa_store_topology(const elsa_store *s);
/* The path given to create/open (owned by s). */
ELSA_API const char *elsa_store_path(const elsa_store *s);
/* The format_version of the file (1). */
ELSA_API int elsa_store_format_version(const elsa_store *s);

/* ---- writing rows ------------------------------------------------------- */

/* Appends one shape with vertex positions X (V x 3): its lengths and bending
 * angles are computed with the store's topology (elsa_mesh_edge_lengths,
 * elsa_mesh_bending_angles) and the row is written at once (memory: one
 * row).  name must be non-empty, shorter than ELSA_STORE_STRING_MAX and new
 * in the store; source (may be NULL) is recorded in /provenance/inputs.
 * Errors: ELSA_EUSAGE (read-only store, an earlier write failed, bad name),
 * ELSA_EINPUT (duplicate name, non-finite position, zero-length edge),
 * ELSA_EIO, ELSA_ENOMEM. */
ELSA_API int elsa_store_append(elsa_context *ctx, elsa_store *s, const char *name,
                               const double *X, const char *source);

typedef struct elsa_store_match {
    int32_t moved;     /* faces found at another index of the template */
    int32_t rotated;   /* faces listed from another corner (same winding) */
    int32_t reversed;  /* faces with the opposite winding */
} elsa_store_match;

/* Records that the store's topology is the manifold m made of the template
 * file's triangles (mesh/manifold.h), in /topology/source; from then on
 * elsa_store_append_mesh takes meshes with the file's triangles and
 * repairs them the same way.  Only on a new store before its first row, and
 * m's faces must be the store's (m is copied).  Errors: ELSA_EUSAGE
 * (otherwise), ELSA_EIO, ELSA_ENOMEM. */
ELSA_API int elsa_store_source_set(elsa_context *ctx, elsa_store *s, const elsa_manifold *m);

/* The repair recorded in /topology/source (owned by s), or NULL when the
 * store's topology is the template file's own triangles. */
ELSA_API const elsa_manifold *elsa_store_source(const elsa_store *s);

/* Appends mesh m after checking that it has the store's connectivity: the
 * same V and F and, face by face, the template's triangles (in a store with
 * a source, elsa_store_source: the template file's V, F and triangles, and
 * the row gets the positions of the repaired vertices,
 * elsa_manifold_positions).  With reorder
 * == 0 any difference is refused (ELSA_EINPUT) with a message naming the
 * first differing face and what differs ("face 12 is (4 9 7), the template
 * has (9 7 4): the same triangle from another corner; reorder matches it").
 * With reorder != 0 the faces may come in any order, rotation or winding as
 * long as they are exactly the template's triangles (as vertex sets, each
 * as often as the template lists it); the row is stored with the template's
 * faces and orientation, and match (may be NULL) counts what was reordered.
 * m's faces need not form a manifold (elsa_mesh_file_read_options.keep_defects): only
 * the match counts.  The caller prefixes the file name. */
ELSA_API int elsa_store_append_mesh(elsa_context *ctx, elsa_store *s, const char *name,
                                    const elsa_mesh *m, const char *source, int reorder,
                                    elsa_store_match *match);

/* A reader that parses mesh files ahead of their use in one background
 * thread (at most depth meshes ahead, default 2), so that an import overlaps
 * parsing with compressing and writing rows; memory stays at depth + 2
 * meshes.  elsa_store_reader_next hands the meshes out in order (*mesh is
 * the caller's to free; NULL after the last one) or returns the first read
 * error with elsa_mesh_read's message; elsa_store_reader_free stops the
 * thread and frees what is left.  Uses elsa_mesh_read, which is
 * thread-safe with one context per thread. */
typedef struct elsa_store_reader elsa_store_reader;

/* Starts the reader over the n files paths[0..n-1] (copied; n may be 0),
 * read with opts (may be NULL: defaults); depth < 1 means 2.  *out is freed
 * with elsa_store_reader_free.  Errors: ELSA_EUSAGE (n < 0, or paths NULL
 * with n > 0), ELSA_ENOMEM (also when the thread cannot be started). */
ELSA_API int elsa_store_reader_alloc(elsa_context *ctx, const char *const *paths, int64_t n,
                                     const elsa_mesh_file_read_options *opts, int depth,
                                     elsa_store_reader **out);
/* The next mesh in *mesh (the caller's, freed with elsa_mesh_free; NULL
 * after the last one, with ELSA_OK) and its elsa_mesh_file_read_info in *info (may be
 * NULL).  Errors: those of elsa_mesh_read (ELSA_EUSAGE, ELSA_EIO,
 * ELSA_EINPUT, ELSA_ENOMEM) for the first file that failed, with its
 * message; the reader stops there (later calls give NULL). */
ELSA_API int elsa_store_reader_next(elsa_context *ctx, elsa_store_reader *r, elsa_mesh **mesh,
                                    elsa_mesh_file_read_info *info);
/* Stops the thread, frees the meshes not handed out and *r, sets *r = NULL;
 * NULL-safe. */
ELSA_API void elsa_store_reader_free(elsa_store_reader **r);

/* ---- reading rows and columns ------------------------------------------ */

/* Number of doubles in one row of matrix which: E, E or 3V. */
ELSA_API int64_t elsa_store_row_width(const elsa_store *s, elsa_store_matrix which);

/* Reads rows row0 .. row0+count-1 of matrix which into out (count x width,
 * row-major).  Errors: ELSA_EUSAGE (rows out of range), ELSA_EINPUT
 * (corrupted data: the message names file, dataset and rows). */
ELSA_API int elsa_store_rows(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                             int64_t row0, int64_t count, double *out);

/* One row: elsa_store_rows(ctx, s, which, row, 1, out). */
ELSA_API int elsa_store_row(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                            int64_t row, double *out);

/* Column col (an edge id for lengths/bending, 3v + c for positions) over all
 * N rows into out (N doubles).  Every row chunk is read once: for many
 * columns, read blocks of rows instead.  Errors: ELSA_EUSAGE (col out of
 * range, unknown matrix), ELSA_EINPUT (corrupted data). */
ELSA_API int elsa_store_column(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                               int64_t col, double *out);

/* ---- column stripes straight from the file ------------------------------- */

/* A matrix is chunked by rows, so reading a stripe of columns over many rows
 * through HDF5 reads every row chunk once per stripe.  Where the rows are
 * stored as plain bytes - no deflate or shuffle (the default; the Fletcher-32
 * checksum is appended after the data and changes nothing), IEEE float64
 * little-endian on a little-endian host, the default sec2 file driver - a
 * stripes reader finds where each selected row lies in the file once and
 * then reads any columns of any of them with one pread per row.
 *
 * These reads bypass HDF5's filters, so elsa_store_stripes_read does NOT
 * verify the checksum.  elsa_store_stripes_read_verified does, where the
 * matrix is chunked by single rows (the default): it sums each row's
 * Fletcher-32 checksum as HDF5 does, piece by piece, and compares it with
 * the stored one once the row's last column arrives.  Otherwise read every
 * row once through elsa_store_rows (which verifies) before relying on
 * stripes.  The reader is valid while s stays open and its selected rows
 * are not rewritten. */
typedef struct elsa_store_stripes elsa_store_stripes;

/* A reader of matrix which over the n store rows rows[0..n-1] (copied) into
 * *out, freed with elsa_store_stripes_free.  A writable store is flushed
 * first (H5Fflush: s is const, but its file is written), so that rows
 * appended or rewritten through s are in the file.  Errors: ELSA_EUSAGE
 * rows out of range or the matrix is not stored as plain bytes (deflated,
 * another driver or byte order: the message says which; callers fall back
 * to elsa_store_rows), ELSA_EINPUT a selected row never written, ELSA_EIO,
 * ELSA_ENOMEM. */
ELSA_API int elsa_store_stripes_alloc(elsa_context *ctx, const elsa_store *s,
                                      elsa_store_matrix which, const int64_t *rows, int64_t n,
                                      elsa_store_stripes **out);

/* 1 when matrix which of s is stored as plain bytes, so that
 * elsa_store_stripes_alloc can serve it; 0 otherwise (never an error). */
ELSA_API int elsa_store_stripes_plain(const elsa_store *s, elsa_store_matrix which);

/* Columns col0..col0+ncols-1 of the selected rows i0..i0+count-1 (indices
 * into rows[]) into out (count x ncols, row-major).  Errors: ELSA_EUSAGE
 * out of range, ELSA_EIO a short read (file truncated meanwhile). */
ELSA_API int elsa_store_stripes_read(elsa_context *ctx, const elsa_store_stripes *r, int64_t i0,
                                     int64_t count, int64_t col0, int64_t ncols, double *out);

/* As elsa_store_stripes_read, and for every row whose columns 0..col0-1
 * were read by earlier calls of this function (in increasing order, col0 =
 * 0 the first time), sums the new columns into the row's checksum; when the
 * row's last column arrives, compares the sum with the checksum stored in
 * the file.  Reading stripes left to right thus verifies every row once;
 * other reads are not summed again.  Mutates the state of the rows read:
 * concurrent calls on one reader must read disjoint rows (elsa stats' two
 * workers each read their half).  Errors: those of elsa_store_stripes_read,
 * ELSA_EINPUT "checksum mismatch" naming the file, matrix and store row. */
ELSA_API int elsa_store_stripes_read_verified(elsa_context *ctx, elsa_store_stripes *r,
                                              int64_t i0, int64_t count, int64_t col0,
                                              int64_t ncols, double *out);

/* 1 when elsa_store_stripes_read_verified can verify the rows (the matrix
 * is chunked by single rows), else 0. */
ELSA_API int elsa_store_stripes_verifies(const elsa_store_stripes *r);

/* Rows not verified yet: n until read_verified has covered every column of
 * every row (rows whose chunk keeps no checksum count as verified); always
 * n when the reader cannot verify. */
ELSA_API int64_t elsa_store_stripes_unverified(const elsa_store_stripes *r);

/* NULL-safe; sets *r to NULL. */
ELSA_API void elsa_store_stripes_free(elsa_store_stripes **r);

/* The row named name in *row; ELSA_EINPUT "no row named ..." when absent
 * or /shapes/names is damaged, ELSA_ENOMEM.  The first call reads all names
 * into an index (a hash table) cached in s: s is const, but that call fills
 * the cache (see the thread note at the top). */
ELSA_API int elsa_store_row_index(elsa_context *ctx, const elsa_store *s, const char *name,
                                  int64_t *row);

/* The name of row into buf (size >= ELSA_STORE_STRING_MAX always fits;
 * longer names are cut to size - 1 bytes).  Errors: ELSA_EUSAGE row out of
 * range, ELSA_EINPUT (corrupted data).  The same for the next function. */
ELSA_API int elsa_store_row_name(elsa_context *ctx, const elsa_store *s, int64_t row, char *buf,
                                 size_t size);

/* The source recorded for row (/provenance/inputs; "" when none; size >=
 * ELSA_STORE_SOURCE_MAX always fits). */
ELSA_API int elsa_store_row_source(elsa_context *ctx, const elsa_store *s, int64_t row,
                                   char *buf, size_t size);

/* The mesh of row: template faces with the stored positions (*out, freed by
 * the caller with elsa_mesh_free).  Errors: ELSA_EUSAGE row out of range,
 * ELSA_EINPUT (corrupted data), ELSA_ENOMEM. */
ELSA_API int elsa_store_row_mesh(elsa_context *ctx, const elsa_store *s, int64_t row,
                                 elsa_mesh **out);

/* ---- labels (/shapes/labels/<key>) --------------------------------------- */

/* Sets label key of row (row < N) to value, creating the key with "" for
 * every other row when new.  key: non-empty, no '/', not "." or "..",
 * shorter than ELSA_STORE_STRING_MAX; value shorter than
 * ELSA_STORE_STRING_MAX.  Errors: ELSA_EUSAGE (read-only store, bad key or
 * value, row out of range), ELSA_EIO. */
ELSA_API int elsa_store_label_set(elsa_context *ctx, elsa_store *s, const char *key, int64_t row,
                                  const char *value);

/* Label key of row into buf ("" when unset).  Errors: ELSA_EUSAGE row out
 * of range or a malformed key (as for elsa_store_label_set), ELSA_EINPUT an
 * unknown key or corrupted data. */
ELSA_API int elsa_store_label_get(elsa_context *ctx, const elsa_store *s, const char *key,
                                  int64_t row, char *buf, size_t size);

/* The label keys are the children of "/shapes/labels": see
 * elsa_store_child_count / elsa_store_child_name. */

typedef struct elsa_store_label_values {
    int32_t n;       /* distinct values, sorted (strcmp), "" included if present */
    char **value;    /* n strings */
    int64_t *count;  /* rows with each value; they sum to N */
} elsa_store_label_values;

/* The distinct values of label key with their counts into *out, freed by
 * the caller with elsa_store_label_values_free (reads the label in blocks;
 * memory grows with the number of distinct values only).  Errors:
 * ELSA_EUSAGE a malformed key, ELSA_EINPUT an unknown key or corrupted
 * data, ELSA_ENOMEM. */
ELSA_API int elsa_store_label_values_alloc(elsa_context *ctx, const elsa_store *s,
                                           const char *key, elsa_store_label_values **out);
/* Frees *v (and its strings) and sets *v = NULL; NULL-safe. */
ELSA_API void elsa_store_label_values_free(elsa_store_label_values **v);

/* A labels CSV: a header "name,<key>,..." then one line per shape.  Fields
 * may be double-quoted ("" is a quote); blank lines are skipped; CRLF is
 * accepted.  Errors (ELSA_EINPUT, naming file and line): no or bad header
 * (first column not "name", empty or duplicate key, key with '/'), a line
 * with a different number of fields (ragged), an empty or duplicate name
 * (naming both lines), a field too long, an unterminated quote. */
typedef struct elsa_store_label_table {
    int32_t n_keys;
    char **keys;      /* n_keys */
    int64_t n_rows;
    char **names;     /* n_rows */
    char **values;    /* n_rows x n_keys, row-major */
    int64_t *lines;   /* n_rows: the line number of each row in the file */
} elsa_store_label_table;

/* Reads the labels CSV at path into *out, freed by the caller with
 * elsa_store_label_table_free.  Errors: ELSA_EINPUT as above, ELSA_EIO
 * (cannot open or read the file), ELSA_ENOMEM. */
ELSA_API int elsa_store_label_table_read(elsa_context *ctx, const char *path,
                                         elsa_store_label_table **out);
/* Frees *t (and its strings) and sets *t = NULL; NULL-safe. */
ELSA_API void elsa_store_label_table_free(elsa_store_label_table **t);

/* ---- results (/results/<name>/<dataset>) ---------------------------------- */

/* Writes a float64 dataset of the given rank (1..ELSA_STORE_MAX_RANK) and
 * dims (each >= 1) at /results/<name>/<dataset> (row-major data), creating
 * the group, replacing an existing dataset.  Chunked by rows (about 64 KiB
 * per chunk) and compressed like the shape matrices (only with deflate > 0).
 * name, dataset: non-empty, no '/', not "." or "..", shorter than
 * ELSA_STORE_STRING_MAX.  Needs a created or updated store.
 * Errors, for this and the next two functions: ELSA_EUSAGE (read-only
 * store, bad name or dataset, bad rank or dims, rows out of range or a
 * negative count), ELSA_EINPUT (/results/<name> is a dataset; write_rows: no
 * such dataset, or not a float64 one), ELSA_EIO. */
ELSA_API int elsa_store_result_write(elsa_context *ctx, elsa_store *s, const char *name,
                                     const char *dataset, int rank, const int64_t *dims,
                                     const double *data);

/* For results too big for memory: creates the dataset (filled with NaN),
 * then write_rows writes rows row0..row0+count-1 along the first dimension
 * (count x the other dims, row-major). */
ELSA_API int elsa_store_result_create(elsa_context *ctx, elsa_store *s, const char *name,
                                      const char *dataset, int rank, const int64_t *dims);
ELSA_API int elsa_store_result_write_rows(elsa_context *ctx, elsa_store *s, const char *name,
                                          const char *dataset, int64_t row0, int64_t count,
                                          const double *data);

/* Rank and dims (ELSA_STORE_MAX_RANK entries suffice) of a result dataset.
 * Errors: ELSA_EUSAGE bad name or dataset, ELSA_EINPUT absent, not
 * floating point, or corrupted. */
ELSA_API int elsa_store_result_dims(elsa_context *ctx, const elsa_store *s, const char *name,
                                    const char *dataset, int *rank, int64_t *dims);

/* Reads a whole result dataset into data, which holds capacity doubles.
 * Errors: those of elsa_store_result_dims, ELSA_EUSAGE when data is too
 * small, ELSA_EINPUT corrupted data. */
ELSA_API int elsa_store_result_read(elsa_context *ctx, const elsa_store *s, const char *name,
                                    const char *dataset, double *data, int64_t capacity);

/* Reads rows row0..row0+count-1 (first dimension) of a result dataset
 * into data (count x the other dims).  Errors: ELSA_EUSAGE (bad name or
 * dataset, a negative count, rows out of range), ELSA_EINPUT (absent, not
 * floating point, corrupted data). */
ELSA_API int elsa_store_result_read_rows(elsa_context *ctx, const elsa_store *s,
                                         const char *name, const char *dataset, int64_t row0,
                                         int64_t count, double *data);

/* ---- groups, datasets and attributes by path -------------------------------- */

/* What is at an absolute path such as "/results/mean": 0 nothing, 1 a
 * group, 2 a dataset. */
ELSA_API int elsa_store_path_kind(const elsa_store *s, const char *path);

/* Children of the group at path, in name order: results are the children of
 * "/results", label keys of "/shapes/labels", datasets of "/results/<name>".
 * An absent group (or a dataset) has 0 children.  Errors: ELSA_EINPUT
 * (child_count: a group that cannot be listed; child_name: no child i, path
 * not a group), ELSA_EUSAGE (child_name: the name does not fit in size). */
ELSA_API int elsa_store_child_count(elsa_context *ctx, const elsa_store *s, const char *path,
                                    int64_t *n);
ELSA_API int elsa_store_child_name(elsa_context *ctx, const elsa_store *s, const char *path,
                                   int64_t i, char *buf, size_t size);

/* Attributes of the object at path, in name order.  Errors: ELSA_EINPUT
 * (no object at path, no attribute i, unreadable), ELSA_EUSAGE (attr_name:
 * the name does not fit in size). */
ELSA_API int elsa_store_attr_count(elsa_context *ctx, const elsa_store *s, const char *path,
                                   int64_t *n);
ELSA_API int elsa_store_attr_name(elsa_context *ctx, const elsa_store *s, const char *path,
                                  int64_t i, char *buf, size_t size);

/* Reads attribute key of the object at path as text: strings as they are
 * (fixed or variable length), numbers formatted with %.17g (vectors of up
 * to 64 joined by ", "), cut to size - 1 bytes.  Errors: ELSA_EINPUT when
 * the object or the attribute is absent, unreadable, or neither text nor
 * numbers. */
ELSA_API int elsa_store_attr_get(elsa_context *ctx, const elsa_store *s, const char *path,
                                 const char *key, char *buf, size_t size);
/* Reads a numeric scalar attribute.  Errors: ELSA_EINPUT absent,
 * unreadable or not one number. */
ELSA_API int elsa_store_attr_get_double(elsa_context *ctx, const elsa_store *s, const char *path,
                                        const char *key, double *value);

/* Writes (replaces) a string / float64 attribute on the object at path,
 * which must lie under /results or /provenance; a missing /results/<name>
 * group is created.  Values up to 60000 bytes (value NULL: "").  Errors:
 * ELSA_EUSAGE (read-only store, path elsewhere, bad key or result name, a
 * value too long), ELSA_EINPUT (no object at path, /results/<name> is a
 * dataset), ELSA_EIO. */
ELSA_API int elsa_store_attr_set(elsa_context *ctx, elsa_store *s, const char *path,
                                 const char *key, const char *value);
ELSA_API int elsa_store_attr_set_double(elsa_context *ctx, elsa_store *s, const char *path,
                                        const char *key, double value);

/* ---- provenance ------------------------------------------------------------ */

/* Records key = value (e.g. "command", "options"; value NULL: "") for this
 * session: on the /provenance group when the store is being created, on a
 * new group /provenance/update_NNN (NNN = 001, 002, ...) during an update.
 * Errors: ELSA_EUSAGE (read-only store, bad key, a value over 60000 bytes),
 * ELSA_EIO. */
ELSA_API int elsa_store_provenance_set(elsa_context *ctx, elsa_store *s, const char *key,
                                       const char *value);
/* The session's provenance group path (owned by s, valid while it is open;
 * for a read-only store "", since it has no session). */
ELSA_API const char *elsa_store_provenance_path(const elsa_store *s);

#ifdef __cplusplus
}
#endif
#endif
