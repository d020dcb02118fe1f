/* elsa stats: principal component analysis in edge-length space.
 *
 * For the n selected length vectors x_i (E each; divided by their sums
 * first with scale_normalise, the paper's Eq. 12) with mean m and centred
 * rows y_i = x_i - m:
 *   variances  lambda_j / (n - 1), lambda_j the eigenvalues of the scatter
 *              Y^T Y, in decreasing order;
 *   modes      phi_j (E), orthonormal, the eigenvectors; sign fixed so that
 *              the entry of largest magnitude (the first such) is positive;
 *   scores     s_ij = phi_j . y_i, so x_i = m + sum_j s_ij phi_j when every
 *              mode is kept;
 *   explained  variance_j / total, total = trace(Y^T Y) / (n - 1);
 *   cumulative the running sum of explained (the compactness curve).
 * Two paths give the same model:
 *   gram       (n < E, the usual case) the n x n centred Gram matrix
 *              G = Y Y^T (stats/data.h: dsyrk over column stripes), its top
 *              k eigenpairs (LAPACK dsyevr) G v_j = lambda_j v_j, then
 *              phi_j = Y^T v_j / sqrt(lambda_j) by a second pass over the
 *              stripes and s_ij = sqrt(lambda_j) v_ij;
 *   covariance (n >= E) the E x E scatter Y^T Y accumulated over blocks of
 *              rows (dsyrk), its top k eigenvectors, scores by a pass.
 * Memory: n^2 (twice, for the kept Gram matrix) + k E for the modes + E k
 * for the bending regression + a stripe; never n x E.
 *
 * Bending angles for walks: the least-squares regression of the (unwrapped,
 * see stats/mean.h) bending angles on the scores,
 *   beta(s) ~ beta_mean + B s     (B E x k, 0 on boundary edges),
 * B = sum_i (u_i - beta_mean) s_i^T (S^T S)^-1; S^T S is diagonal.
 */
#ifndef ELSA_STATS_PCA_H
#define ELSA_STATS_PCA_H

#include "stats/data.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum elsa_stats_pca_method {
    ELSA_STATS_PCA_AUTO = 0,      /* gram when n < E, else covariance */
    ELSA_STATS_PCA_GRAM = 1,
    ELSA_STATS_PCA_COVARIANCE = 2
} elsa_stats_pca_method;

typedef struct elsa_stats_pca_options {
    int32_t modes;                 /* k; 0 (default): every mode of non-zero
                                      variance, at most min(n - 1, E) */
    int method;                    /* elsa_stats_pca_method (AUTO) */
    int bending;                   /* fit the bending regression (default 1) */
    int keep_gram;                 /* keep the centred Gram matrix for
                                      leave-one-out (stats/quality.h): -1
                                      (default) auto, kept when n <= 4096;
                                      0 never; 1 always */
    elsa_stats_data_options data;  /* scale_normalise, block and stripe sizes */
} elsa_stats_pca_options;

/* The documented defaults. */
ELSA_API elsa_stats_pca_options elsa_stats_pca_options_default(void);

/* Zero variance: an eigenvalue below this times the largest is
 * numerically zero (the mode is not formed). */
#define ELSA_STATS_PCA_RANK_TOL 1e-12

typedef struct elsa_stats_pca {
    int64_t n;            /* rows used */
    int32_t E, k;         /* edges, modes */
    int method;           /* the path taken (GRAM or COVARIANCE) */
    int scale_normalise;
    int64_t *rows;        /* n store rows */
    double *mean;         /* E (in the scaled space) */
    double *modes;        /* k x E, orthonormal rows */
    double *variances;    /* k */
    double *explained;    /* k */
    double *cumulative;   /* k */
    double total_variance;
    double *scores;       /* n x k */
    double *scale;        /* n: row sums with scale_normalise, else 1 */
    double mean_scale;    /* their mean */
    double *row_norms2;   /* n: ||y_i||^2 */
    double *gram;         /* n x n centred Gram matrix, or NULL */
    double *bending_mean; /* E, NaN on boundary edges; NULL without bending */
    double *bending_modes;/* E x k: B; NULL without bending */
    char where[ELSA_STATS_WHERE_MAX];
    /* timings (seconds) and the Gram step's work */
    double seconds_read, seconds_gram, seconds_eigen, seconds_modes, seconds_bending,
        seconds_total, gram_flops;
} elsa_stats_pca;

/* PCA of the selected rows of s (sel->n >= 2) into *out, freed by the
 * caller with elsa_stats_pca_free.  opts may be NULL.  The
 * passes over the data run on two threads of their own, and with the Gram
 * method OpenBLAS is set to one thread (process-wide, like its own
 * openblas_set_num_threads) for the call's duration and restored after.
 * Errors: ELSA_EUSAGE modes < 0 or > min(n - 1, E) (the message says the
 * bound), an unknown method;
 * ELSA_EINPUT fewer than 2 rows, bad lengths, a damaged store (checksum),
 * every row identical, an asked-for mode with zero variance (the message
 * gives the rank); ELSA_ENUMERIC the eigensolver failed; ELSA_EIO,
 * ELSA_ENOMEM. */
ELSA_API int elsa_stats_pca_run(elsa_context *ctx, const elsa_store *s,
                                const elsa_stats_selection *sel,
                                const elsa_stats_pca_options *opts, elsa_stats_pca **out);

/* The same on data already loaded (no bending regression: s is not known);
 * *out is freed with elsa_stats_pca_free.  Errors: ELSA_EUSAGE (modes,
 * method), ELSA_EINPUT (fewer than 2 rows, every row identical, an asked-for
 * mode with zero variance), ELSA_ENUMERIC, ELSA_EIO (reading d's rows back),
 * ELSA_ENOMEM. */
ELSA_API int elsa_stats_pca_data(elsa_context *ctx, const elsa_stats_data *d,
                                 const elsa_stats_pca_options *opts, elsa_stats_pca **out);

/* Frees *p and sets *p = NULL; NULL-safe. */
ELSA_API void elsa_stats_pca_free(elsa_stats_pca **p);

/* Writes the model under /results/<name>/: mean, modes, variances,
 * explained, cumulative, scores, rows, scale, row_norms2, gram (when kept),
 * bending_mean and bending_modes (when fitted), with attributes modes, n,
 * E, method, scale_normalise, where, total_variance on the group.  s must be
 * created or opened for update.  Errors (from elsa_store_result_write and
 * elsa_store_attr_set): ELSA_EUSAGE (a read-only store, a bad name),
 * ELSA_EINPUT (/results/<name> is a dataset), ELSA_EIO; ELSA_ENOMEM. */
ELSA_API int elsa_stats_pca_write(elsa_context *ctx, elsa_store *s, const char *name,
                                  const elsa_stats_pca *p);

/* Reads a model written by elsa_stats_pca_write into *out (freed with
 * elsa_stats_pca_free).  Errors: ELSA_EINPUT when /results/<name> is absent,
 * is not a PCA of this store's edges or is damaged; ELSA_ENOMEM. */
ELSA_API int elsa_stats_pca_read(elsa_context *ctx, const elsa_store *s, const char *name,
                                 elsa_stats_pca **out);

/* Scores of a length vector L (E, unscaled: it is scaled like the training
 * rows) on the first k modes (k <= p->k) into scores (k); *residual (may be
 * NULL) the norm of what the k modes leave out, in the model's space. */
ELSA_API void elsa_stats_pca_project(const elsa_stats_pca *p, const double *L, int32_t k,
                                     double *scores, double *residual);

/* The shape point at scores c (k values, for modes 1..k, k <= p->k):
 * L = (m + sum_j c_j phi_j) times p->mean_scale (so a scale-normalised
 * model gives shapes of the average size), and when beta is given (and the
 * model has the regression) beta = wrap(beta_mean + B c) (NaN on boundary
 * edges). */
ELSA_API void elsa_stats_pca_shape(const elsa_stats_pca *p, int32_t k, const double *c,
                                   double *L, double *beta);

#ifdef __cplusplus
}
#endif
#endif
