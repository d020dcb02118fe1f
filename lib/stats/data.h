/* elsa stats: the selected rows of a store, read once, and their centred
 * Gram matrix.
 *
 * Every analysis in elsa stats needs the n x n inner products of the
 * centred length vectors (PCA by the Gram trick, distances, leave-one-out)
 * and then, once more, the rows themselves (to form the modes).  The store
 * is chunked by rows, while the Gram matrix wants columns: a block of rows
 * alone can only give the inner products within the block.  So the rows are
 * read from HDF5 once, in blocks of about block_bytes, (scaled when asked,)
 * summed for the mean, and written as raw doubles to an unlinked temporary
 * "spill" file (n x E row-major).  The Gram matrix is then accumulated over
 * column stripes of the spill, each n x w with w chosen so the stripe is
 * about stripe_bytes, centred by the mean and passed to BLAS dsyrk:
 *
 *     G = sum_stripes (X_s - 1 m_s^T)(X_s - 1 m_s^T)^T      (n x n)
 *
 * Memory: G (n^2 doubles) + one stripe + one block of rows + the mean;
 * never the n x E matrix (the spill lives in the file system: n E doubles
 * of disk or page cache, released when the data object is freed).
 *
 * Direct mode (the default, whenever the store keeps its lengths as plain
 * bytes, i.e. was not made with --deflate): no spill at all.  The first
 * pass still reads every row through HDF5, which verifies its checksum, and
 * checks and sums it; later stripes and rows are read straight from the
 * store file (elsa_store_stripes), scaled on the way.  The values are the
 * same bit for bit as through the spill; on a 600 x 174,306 store it saved
 * the spill's 837 MB write and half the read time.
 *
 * Single pass (opts.gram, as PCA asks): where the store also keeps each row
 * in a chunk of its own (the default) and rows are not scale-normalised, no
 * first pass either.  The stripes reader verifies every row's checksum
 * itself as the stripes arrive (elsa_store_stripes_read_verified), and each
 * stripe is checked, summed for its columns' mean, centred and added to the
 * Gram matrix: the store is read once before the modes.  Same values bit
 * for bit as the two passes.
 *
 * Every pass over stripes runs on two workers, each reading half the rows,
 * then centring half the columns, then doing half the BLAS work, single-
 * threaded (lib/stats/stripe_pass.c says why).
 */
#ifndef ELSA_STATS_DATA_H
#define ELSA_STATS_DATA_H

#include "stats/selection.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_stats_data_options {
    int scale_normalise;   /* divide every row by the sum of its lengths, the
                              paper's Eq. 12 (default 0) */
    int64_t block_bytes;   /* rows read per HDF5 call, in bytes (default 4 MiB) */
    int64_t stripe_bytes;  /* bytes of one n x w stripe (default 0: 8 MiB;
                              elsa_stats_pca_run makes it as large as its modes,
                              8 k E bytes, within 8..32 MiB) */
    const char *spill_dir; /* folder of the spill file (default $TMPDIR, else /tmp) */
    int direct;            /* read stripes straight from the store when its lengths
                              are plain bytes (default 1); 0: always spill */
    int gram;              /* form the centred Gram matrix at load, in the same
                              pass where possible (above), and keep it for
                              elsa_stats_data_gram (default 0) */
} elsa_stats_data_options;

/* The documented defaults. */
ELSA_API elsa_stats_data_options elsa_stats_data_options_default(void);

typedef struct elsa_stats_data elsa_stats_data;

/* Reads the selected rows of the lengths matrix of s into *out, freed by
 * the caller with elsa_stats_data_free.  opts may be NULL.
 * Errors: ELSA_EINPUT an empty selection, a length that is not positive and
 * finite (naming row and edge), ELSA_EIO the spill file, the store's own
 * read errors (elsa_store_rows, elsa_store_stripes_alloc/_read_verified),
 * ELSA_ENOMEM.  Direct mode (above) reads s later: keep s open while the
 * data object is used. */
ELSA_API int elsa_stats_data_load(elsa_context *ctx, const elsa_store *s,
                                  const elsa_stats_selection *sel,
                                  const elsa_stats_data_options *opts, elsa_stats_data **out);

/* Builds a data object from the n x E row-major matrix X in memory (copied
 * to a spill file; X is not kept); its rows are numbered 0..n-1.  For tests
 * and for data that do not come from a store.  *out is freed with
 * elsa_stats_data_free.  opts may be NULL (only scale_normalise,
 * stripe_bytes and spill_dir apply).  Errors: ELSA_EINPUT n < 1 or E < 1, a
 * length outside [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX] (mesh/geometry.h); ELSA_EIO the spill file;
 * ELSA_ENOMEM. */
ELSA_API int elsa_stats_data_from_matrix(elsa_context *ctx, int64_t n, int32_t E,
                                         const double *X, const elsa_stats_data_options *opts,
                                         elsa_stats_data **out);

/* Frees *d (closing its spill file) and sets *d = NULL; NULL-safe. */
ELSA_API void elsa_stats_data_free(elsa_stats_data **d);

/* Rows n (of the selection) and columns E (edges). */
ELSA_API int64_t elsa_stats_data_n(const elsa_stats_data *d);
ELSA_API int32_t elsa_stats_data_E(const elsa_stats_data *d);
/* The arrays below are owned by d (borrowed: valid until
 * elsa_stats_data_free, not to be freed by the caller). */
/* The mean row (E), after scaling. */
ELSA_API const double *elsa_stats_data_mean(const elsa_stats_data *d);
/* The divisor of every row (n): its length sum with scale_normalise, else 1. */
ELSA_API const double *elsa_stats_data_scale(const elsa_stats_data *d);
/* The store rows (n; 0..n-1 for data from a matrix). */
ELSA_API const int64_t *elsa_stats_data_rows(const elsa_stats_data *d);
ELSA_API int elsa_stats_data_scale_normalised(const elsa_stats_data *d);

/* Rows i0..i0+count-1 (of the selection), scaled, not centred, into out
 * (count x E).  Errors (also of the two functions below): ELSA_EUSAGE rows
 * or columns out of range, ELSA_EIO reading the spill or the store file
 * (elsa_store_stripes_read). */
ELSA_API int elsa_stats_data_read_rows(elsa_context *ctx, const elsa_stats_data *d, int64_t i0,
                                       int64_t count, double *out);

/* Rows i0..i0+count-1, columns c0..c0+w-1, scaled, not centred, into out
 * (count x w). */
ELSA_API int elsa_stats_data_read_block(elsa_context *ctx, const elsa_stats_data *d, int64_t i0,
                                        int64_t count, int32_t c0, int32_t w, double *out);

/* Columns c0..c0+w-1 of every row, centred by the mean, into out (n x w). */
ELSA_API int elsa_stats_data_read_stripe(elsa_context *ctx, const elsa_stats_data *d,
                                         int32_t c0, int32_t w, double *out);

/* Columns per stripe the options ask for. */
ELSA_API int32_t elsa_stats_data_stripe_width(const elsa_stats_data *d);

/* The centred Gram matrix G (n x n, row-major, both triangles filled).
 * Cost n^2 E flops (dsyrk), reported in *flops (may be NULL); a copy when
 * it was formed at load (opts.gram).  Errors: ELSA_EIO (reading the rows,
 * as above), ELSA_ENOMEM. */
ELSA_API int elsa_stats_data_gram(elsa_context *ctx, const elsa_stats_data *d, double *G,
                                  double *flops);

/* Seconds spent reading the store (and writing the spill) at load, and
 * forming the Gram matrix there (opts.gram; in the single pass: dsyrk's
 * share of it, the reading and checking counted as read). */
ELSA_API double elsa_stats_data_seconds_read(const elsa_stats_data *d);
ELSA_API double elsa_stats_data_seconds_gram(const elsa_stats_data *d);

/* 1 when stripes and rows come straight from the store file (no spill). */
ELSA_API int elsa_stats_data_direct(const elsa_stats_data *d);

/* 1 when the load read the store once, checksums verified by the stripes,
 * and formed the Gram matrix on the way (see Single pass above). */
ELSA_API int elsa_stats_data_single_pass(const elsa_stats_data *d);

#ifdef __cplusplus
}
#endif
#endif
