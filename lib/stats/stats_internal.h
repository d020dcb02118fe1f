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

/* One stripe of a pass: columns c0..c0+w-1 of all n rows in S (n x w),
 * filled (returning a status) or used. */
typedef int (*stats_stripe_fill)(elsa_context *ctx, void *arg, int32_t c0, int32_t w, double *S);
typedef void (*stats_stripe_use)(void *arg, int32_t c0, int32_t w, const double *S);

/* A pass over the stripes of w columns (the last one narrower) of n x E
 * data, in column order: prepare fills S (n x w) on a reader thread, one
 * stripe ahead of consume, which uses S on the calling thread.  prepare must
 * not touch what consume uses, nor allocate through ctx (it gets a context
 * of its own; its error is moved to ctx).  The first error stops the pass
 * and is returned; the stripes prepared before it are consumed in order.
 * Runs on the calling thread alone when there is one stripe or no thread
 * can be made. */
int stats_stripe_pass(elsa_context *ctx, int64_t n, int32_t E, int32_t w,
                      stats_stripe_fill prepare, stats_stripe_use consume, void *arg);

/* Deterministic normal random numbers: splitmix64-seeded xoshiro256**. */
typedef struct stats_rng {
    uint64_t s[4];
} stats_rng;
void stats_rng_seed(stats_rng *r, uint64_t seed);
double stats_rng_uniform(stats_rng *r);
double stats_rng_normal(stats_rng *r);

#endif
