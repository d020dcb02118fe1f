/* elsa store internals shared by the module's files.  Not installed. */
#ifndef ELSA_STORE_INTERNAL_H
#define ELSA_STORE_INTERNAL_H

#include <hdf5.h>

#include "store/store.h"
#include "mesh/manifold.h"

/* Row names of a store: an open-addressing hash from name to row, filled
 * lazily (first lookup or append). */
typedef struct store_names {
    int loaded;
    int64_t n, cap;     /* entries, slots (power of two) */
    char **key;         /* cap slots, NULL when empty */
    int64_t *row;       /* cap slots */
} store_names;

/* Template triangles sorted by their vertex set, for reorder matching. */
typedef struct store_face_index {
    int32_t *key;       /* F x 4: sorted (a, b, c) and the face id */
    uint8_t *used;      /* F scratch flags */
} store_face_index;

/* State that const readers may fill lazily (the handle points to it). */
typedef struct store_cache {
    store_names names;
    store_face_index faces;
} store_cache;

struct elsa_store {
    char *path;          /* as given */
    char *tmp_path;      /* the file being written (create/update), else NULL */
    int writable, creating;
    int broken;          /* a write failed midway: commit refused */
    int version;
    int lock_fd;         /* update: OFD-locked descriptor of the original */
    int tmp_fd;          /* OFD-locked descriptor of the temporary file, -1 */
    int64_t stale_removed; /* temporaries of dead writers removed when it opened */
    elsa_store_options opts;
    hid_t file;
    hid_t d_names, d_inputs, d_lengths, d_bending, d_positions;
    elsa_topology *topo;
    elsa_manifold *source; /* /topology/source: the template file's triangles
                            * and the repair made of them; NULL when none */
    int32_t V;
    int64_t N, N0;       /* rows now, rows when opened */
    double *work;        /* 2E doubles: lengths and bending of one row */
    char prov_path[64];  /* "/provenance" or "/provenance/update_NNN" */
    int prov_made;
    store_cache *cache;
};

/* HDF5's automatic error printing is off between begin and end. */
typedef struct store_quiet {
    H5E_auto2_t func;
    void *data;
} store_quiet;

static inline store_quiet store_quiet_begin(void)
{
    store_quiet q;
    H5Eget_auto2(H5E_DEFAULT, &q.func, &q.data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    return q;
}

static inline void store_quiet_end(store_quiet q)
{
    H5Eset_auto2(H5E_DEFAULT, q.func, q.data);
}

/* The handle's life cycle (store.c): a new handle for path with no HDF5
 * objects open; closing its datasets; closing everything and freeing it,
 * removing the temporary file when remove_tmp; the file access properties
 * of every store (close them). */
elsa_store *store_new(elsa_context *ctx, const char *path);
void store_close_handles(elsa_store *s);
void store_destroy(elsa_store *s, int remove_tmp);
hid_t store_file_access(void);

/* Refuses (ELSA_EUSAGE) options out of range (create.c). */
int store_check_options(elsa_context *ctx, const elsa_store_options *o);

/* Temporary files and locking (commit.c).  store_temp_create makes an empty
 * temporary file beside path (mode 0666 & ~umask), its name in *tmp
 * (malloc'd); store_lock_original locks the committed file at path against
 * other updaters (OFD lock, which does not interfere with HDF5's flock of
 * readers) and returns its descriptor in *out_fd; store_copy_to copies the
 * file open at src to the (empty) file tmp, keeping src's mode;
 * store_fsync_path flushes a file or directory (0, else -1 with errno). */
int store_temp_create(elsa_context *ctx, elsa_store *s, const char *path, char **tmp);
int store_lock_original(elsa_context *ctx, const char *path, int *out_fd);
int store_copy_to(elsa_context *ctx, const char *path, int src, const char *tmp);
int store_fsync_path(const char *path, int directory);

/* Raises status with "<file>: <object>: <formatted> (HDF5: <innermost
 * HDF5 message>)", the HDF5 part only when its error stack holds one, and
 * clears the stack.  object may be NULL. */
int store_h5_error(elsa_context *ctx, const elsa_store *s, int status, const char *object,
                   const char *fmt, ...) ELSA_PRINTF(5, 6);

/* A fixed-length NUL-terminated UTF-8 string type of size bytes (close it). */
hid_t store_string_type(size_t size);

/* Dataset creation properties: chunk dims (rank), shuffle + deflate (level
 * < 0: s->opts.deflate) + Fletcher-32, fill value fill (NULL: none). */
hid_t store_dcpl(const elsa_store *s, int rank, const hsize_t *chunk, int level, hid_t type,
                 const void *fill);

/* Dataset access properties with a chunk cache holding a few chunks of
 * chunk_bytes. */
hid_t store_dapl(size_t chunk_bytes);

/* Writes a scalar string / int64 / double attribute (replacing). */
int store_attr_string(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, const char *value);
int store_attr_int64(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                     const char *key, int64_t value);
int store_attr_double(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, double value);

/* Validates a single path component (name of a result, dataset, label key):
 * non-empty, no '/', not "." or "..", shorter than ELSA_STORE_STRING_MAX. */
int store_check_component(elsa_context *ctx, const char *what, const char *name);

/* Writes value into element row of the 1-D fixed-string dataset d (width
 * bytes per element). */
int store_write_string(elsa_context *ctx, const elsa_store *s, hid_t d, const char *dname,
                       size_t width, int64_t row, const char *value);
/* Reads element row of the 1-D fixed-string dataset d into buf. */
int store_read_string(elsa_context *ctx, const elsa_store *s, hid_t d, const char *dname,
                      size_t width, int64_t row, char *buf, size_t size);

/* Ensures the name index is loaded; adds a name. */
int store_names_load(elsa_context *ctx, const elsa_store *s);

/* Called for each row's text of a string dataset (NUL-terminated, at most
 * ELSA_STORE_STRING_MAX - 1 bytes, writable); a nonzero return stops the
 * walk and is its result. */
typedef int (*store_text_visit)(elsa_context *ctx, const elsa_store *s, char *text, int64_t row,
                                void *arg);

/* Reads the N rows of the string dataset d (named path in messages) in
 * blocks and calls visit for each in row order.  ELSA_OK, ELSA_ENOMEM, an
 * unreadable block (ELSA_EINPUT naming path and the rows), or visit's
 * first nonzero return. */
int store_texts_each(elsa_context *ctx, const elsa_store *s, hid_t d, const char *path,
                     store_text_visit visit, void *arg);
int64_t store_names_find(const store_names *nm, const char *name);
int store_names_add(elsa_context *ctx, store_names *nm, const char *name, int64_t row);
void store_names_clear(store_names *nm);

/* Reads a string attribute of obj (fixed or variable length) into buf;
 * returns 1 when present and a string, 0 when absent, -1 when unreadable,
 * -2 when not a string. */
int store_read_string_attr(hid_t obj, const char *key, char *buf, size_t size);

/* The dataset of matrix which and its path (-1 and "?" for an unknown one). */
hid_t store_matrix_dataset(const elsa_store *s, elsa_store_matrix which, const char **name);

/* An int32 dataset [rows, cols] (or [rows] when cols is 0) with a
 * description attribute, deflated like the topology. */
int store_write_ints(elsa_context *ctx, const elsa_store *s, const char *name,
                     const int32_t *data, hsize_t rows, hsize_t cols, const char *desc);

/* Opens dataset name, checks its class (H5T_INTEGER, H5T_FLOAT, H5T_STRING)
 * and rank, returns it and its dims; row_bytes sizes the chunk cache (0:
 * default).  Errors (ELSA_EINPUT, -1 returned): missing, unreadable, wrong
 * class or rank. */
hid_t store_open_checked(elsa_context *ctx, const elsa_store *s, const char *name,
                         H5T_class_t cls, int rank, hsize_t *dims, size_t row_bytes);

/* Checks the open dataset d: class cls (strings fixed-length and at most
 * ELSA_STORE_SOURCE_MAX wide) and rank in [min_rank, max_rank].  NULL when
 * it passes, with *rank and dims (max_rank entries of room) filled; else
 * why not ("wrong rank", "not integer", ...). */
const char *store_dataset_shape(hid_t d, H5T_class_t cls, int min_rank, int max_rank, int *rank,
                                hsize_t *dims);

/* Reads /topology/source into s->source when the store has it (open). */
int store_source_read(elsa_context *ctx, elsa_store *s);

/* Refuses (ELSA_EINPUT naming the dataset) a chunked dataset whose extent
 * needs more chunks than the file holds or than were written. */
int store_check_written(elsa_context *ctx, const elsa_store *s, hid_t d, const char *name);

/* 1 when text is valid UTF-8 (with names != 0: and has no control
 * characters), else 0. */
int store_text_ok(const char *text, int names);

/* Extends every label dataset to s->N rows (commit). */
int store_labels_extend(elsa_context *ctx, elsa_store *s);

/* Creates the session's provenance group if needed and returns it (close). */
hid_t store_provenance_group(elsa_context *ctx, elsa_store *s);


/* HDF5's Fletcher-32 chunk checksum (H5Z_FILTER_FLETCHER32) of a chunk of
 * total bytes (even), accumulated over pieces in any order and grouping:
 * store_fletcher_add sums nbytes (even) bytes that lie offset (even) bytes
 * into the chunk; store_fletcher_value gives the checksum HDF5 stores once
 * every byte was added exactly once.  Start from {0}. */
typedef struct store_fletcher {
    uint32_t sum1, sum2;
    int nonzero;
} store_fletcher;
void store_fletcher_add(store_fletcher *f, const void *bytes, uint64_t nbytes, uint64_t offset,
                        uint64_t total);
uint32_t store_fletcher_value(const store_fletcher *f);

#endif
