/* elsa stats internals shared by the files of lib/stats.  Not installed;
 * the functions are hidden (no ELSA_API). */
#ifndef ELSA_STATS_INTERNAL_H
#define ELSA_STATS_INTERNAL_H

#include "stats/data.h"

/* One streaming pass over the bending angles of rows[0..n-1] of s: every
 * row is unwrapped to the representative nearest the first row's angle
 * (elsa_interp_unwrap), so angles near +-pi average correctly.
 *   mean (E, out): the mean of the unwrapped angles, wrapped into [-pi, pi]
 *                  (NaN on boundary edges);
 *   W (n x k, may be NULL), B (E x k, out when W is given): B = sum_i
 *                  (u_i - mean) W_i^T, the least-squares regression
 *                  coefficients of the angles on the scores when W = S
 *                  (S^T S)^-1 (0 on boundary edges).
 * With W, where the store keeps the bending matrix as plain bytes in chunks
 * of one row, the pass goes by column stripes (two of about stripe_bytes in
 * all; <= 0: 8 MiB), their checksums verified on the way; else by blocks of
 * rows through HDF5. */
int stats_bending_pass(elsa_context *ctx, const elsa_store *s, const int64_t *rows, int64_t n,
                       const double *W, int32_t k, int64_t stripe_bytes, double *mean, double *B);

/* Columns of an n-row stripe of about stripe_bytes (<= 0: 8 MiB), at least
 * 256 and at most E. */
int32_t stats_stripe_width(int64_t stripe_bytes, int64_t n, int32_t E);

/* A pass over the column stripes of n x E data, w columns each (the last
 * one narrower), in column order, on two workers (the calling thread and
 * one more; BLAS single-threaded meanwhile).  For each stripe at column c0
 * of wc columns, in a buffer S (n x wc, row-major):
 *   fill    worker part (0 or 1) puts rows i0..i0+count-1 at S + i0 wc
 *           (always the same half of the rows; on a context of its own:
 *           the error is moved to the caller's), returns a status;
 *   columns (may be NULL) then works on columns j0..j0+cnt-1 of all rows
 *           (each worker its half);
 *   use     then does its part (0 or 1) of the work on S (BLAS; the two
 *           parts must write disjoint memory).
 * Work done on each row as it arrives belongs in fill (the row is still in
 * cache; the columns stage is a pass over the stripe and a barrier more).
 * The first failing fill stops the pass (the first half's error first).
 * Without a second thread both workers' stages run on the calling thread
 * (fill as part 0 with all the rows). */
typedef struct stats_stripe_job {
    int64_t n;
    int32_t E, w;
    int (*fill)(elsa_context *ctx, void *arg, int part, int64_t i0, int64_t count, int32_t c0,
                int32_t wc, double *S);
    void (*columns)(void *arg, int32_t c0, int32_t wc, int32_t j0, int32_t cnt, double *S);
    void (*use)(void *arg, int part, int32_t c0, int32_t wc, const double *S);
    void *arg;
    double *S; /* a buffer of at least n w doubles to use, or NULL: the pass
                  allocates its own (elsa_malloc_large) */
} stats_stripe_job;

int stats_stripe_pass(elsa_context *ctx, const stats_stripe_job *job);

/* The stripe buffer of d (n x elsa_stats_data_stripe_width(d) doubles),
 * owned by d and kept from pass to pass: on this kind of machine the
 * first touch of fresh pages (a fault every 4 KiB) costs more than a
 * pass's own work on them.  Allocated on the first call; NULL when out of
 * memory (reported on ctx). */
double *stats_data_stripes(elsa_context *ctx, elsa_stats_data *d);

/* The vector d's passes subtract from every row before the Gram and modes
 * products (E): the mean, or in the single pass (which knows the mean only
 * at its end) the first row. */
const double *stats_data_shift(const elsa_stats_data *d);

/* Rows i0..i0+count-1, columns c0..c0+wc-1 of d less the shift, as
 * elsa_stats_data_read_block reads them (X: count x wc). */
int stats_data_read_shifted(elsa_context *ctx, const elsa_stats_data *d, int64_t i0,
                            int64_t count, int32_t c0, int32_t wc, double *X);

/* The Gram matrix formed at load (opts.gram), now the caller's (to free
 * with elsa_free); NULL when there is none.  d keeps none afterwards. */
double *stats_data_take_gram(elsa_stats_data *d);

/* Part 0 or 1 of G += S S^T (S n x w row-major, G n x n, lower triangle),
 * split by rows so the parts cost the same and write disjoint blocks. */
void stats_gram_part(int part, int64_t n, int32_t w, const double *S, double *G);

#endif
