/* elsa procrustes: generalised Procrustes analysis, exactly R shapes'
 * procGPA (version 1.2.7: procrustesGPA / fgpa / rgpa / sgpa / bgpa), at
 * mesh scale.  Conventions in procrustes/set.h.
 *
 * The algorithm (Goodall 1991, Ten Berge 1977; Dryden & Mardia 7.3):
 *  0. centre every configuration; dif(Y) = sum_i ||Y_i - Ybar||^2 /
 *     (n S(Ybar)^2) is the objective.
 *  1. rotation sweeps (rgpa): unless dif <= tol1 already, repeat: for
 *     i = 1..n in order, rotate Y_i onto the mean of the others (current
 *     values, so later shapes see earlier updates); until a sweep lowers
 *     dif by no more than tol1.
 *  2. with scaling (fgpa): then repeat {scaling step; rotation sweeps} at
 *     least once, until one such round lowers dif by no more than tol2.  The
 *     scaling step multiplies Y_i by sqrt(sum_j ||Y_j||^2 / ||Y_i||^2) |phi_i|,
 *     phi the leading eigenvector of the n x n correlation matrix of the
 *     vectorised Y_i; it keeps sum ||Y_i||^2.  Without scaling only step 1
 *     (fgpa.rot).
 *  3. mean = average of the fitted Y_i, not rescaled (as procGPA with the
 *     default tangentcoords = "residual"; with "partial" or "expomap" the mean
 *     and the fitted configurations are scaled to unit centroid size, as R).
 *  4. rho_i = riemdist(X_i, mean) (R uses reflect = FALSE here even when
 *     the GPA allows reflections; so does elsa), size_i = S(X_i),
 *     rmsrho = sqrt(mean rho_i^2), rmsd1 = sqrt(mean sin^2 rho_i).
 *  5. tangent coordinates: residual Y_i - mean; partial (I - g g^T) z_i with
 *     z_i, g the pre-shapes of Y_i and of the mean; expomap the partial ones
 *     scaled to length rho_i.  PCA of them (prcomp: columns centred, n - 1
 *     divisor): sdev, percent = 100 sdev^2 / sum sdev^2, scores (R's
 *     rawscores), loadings.  Partial/expomap vectors are expressed in
 *     centred k x m coordinates instead of R's Helmertized (k - 1) m ones: an
 *     isometry, so sdev, percent and scores are the same.
 *
 * Every inner product the iteration needs is tr(Q_i^T X_i^T X_j Q_j) b_i b_j
 * with Y_i = b_i X_i Q_i, so after one (n m) x (n m) cross-product matrix
 * (BLAS dsyrk, O(n^2 m^2 k)) an iteration costs O(n^2 m^3) whatever k is;
 * the landmarks are touched again only for the mean, rho and loadings.
 * Memory: the set (n k m doubles) + (n m)^2 + O(n^2 + modes k m).
 */
#ifndef ELSA_PROCRUSTES_GPA_H
#define ELSA_PROCRUSTES_GPA_H

#include "procrustes/set.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum elsa_procrustes_tangent {
    ELSA_PROCRUSTES_TANGENT_RESIDUAL = 0, /* R tangentcoords = "residual" (default) */
    ELSA_PROCRUSTES_TANGENT_PARTIAL = 1,  /* "partial" */
    ELSA_PROCRUSTES_TANGENT_EXPOMAP = 2   /* "expomap" */
} elsa_procrustes_tangent;

typedef struct elsa_procrustes_gpa_options {
    int scale;        /* 1: rotation and scaling (procGPA scale = TRUE); 0: rotation only */
    int reflect;      /* 0: rotations only; 1: orthogonal matrices */
    double tol1;      /* rotation sweeps: stop at a decrease <= tol1 (1e-5) */
    double tol2;      /* scaling rounds: stop at a decrease <= tol2 (1e-5) */
    elsa_procrustes_tangent tangent; /* residual; ignored (residual) without scaling, as R */
    int32_t n_modes;  /* PCA loadings to return (default 0; at most n_pc) */
    int max_sweeps;   /* cap on rotation sweeps in all (default 10000; R has none) */
} elsa_procrustes_gpa_options;

/* The documented defaults: scale 1, reflect 0, tol1 = tol2 = 1e-5,
 * residual, 0 modes, max_sweeps 10000. */
ELSA_API elsa_procrustes_gpa_options elsa_procrustes_gpa_options_default(void);

typedef struct elsa_procrustes_gpa {
    int64_t n;
    int32_t k;
    int m;
    double *mean;      /* k x m: R's mshape */
    double *scale;     /* n: the total scale b_i applied to the centred X_i */
    double *rotation;  /* n x m x m: Q_i, fitted_i = b_i X_c,i Q_i (then scaled to unit
                          centroid size when unit_size, as R with partial/expomap) */
    int unit_size;     /* mean and fitted configurations have unit centroid size */
    double *rho;       /* n: Riemannian distance of X_i to the mean */
    double *size;      /* n: centroid size of X_i */
    double rmsrho, rmsd1;
    double objective;  /* final dif (R's Gpa), the initial one in objective0 */
    double objective0;
    int sweeps;        /* rotation sweeps in all */
    int rounds;        /* scaling rounds (R's I.no.; 0 without scaling) */
    int converged;     /* 0 when max_sweeps stopped it */
    int32_t n_pc;      /* min(n, k m) principal components */
    double *sdev;      /* n_pc */
    double *percent;   /* n_pc */
    double GSS;        /* sum (n - 1) sdev^2 */
    double *scores;    /* n x n_pc (R's rawscores, up to the sign of each column) */
    int32_t n_modes;
    double *loadings;  /* n_modes x k x m: unit loading vectors (R's pcar columns, reordered
                          from R's coordinate-major vec to k x m, up to sign) */
} elsa_procrustes_gpa;

/* GPA of the set (n >= 2; every row put).  opts may be NULL (defaults).
 * *out is allocated; free with elsa_procrustes_gpa_free.  The set's
 * cross-product cache is filled (non-const s; see procrustes/set.h).
 * Errors: ELSA_EUSAGE (bad options, rows missing), ELSA_EINPUT (n < 2),
 * ELSA_ENUMERIC (an eigen- or singular-value solve failed, or the mean
 * collapsed to one point), ELSA_ENOMEM; when max_sweeps ran out *out is
 * filled, converged is 0 and ELSA_ENUMERIC is returned with a message
 * (otherwise *out is NULL on error). */
ELSA_API int elsa_procrustes_gpa_run(elsa_context *ctx, elsa_procrustes_set *s,
                                     const elsa_procrustes_gpa_options *opts,
                                     elsa_procrustes_gpa **out);

/* Fitted configuration i (k x m) of a GPA run on s into out. */
ELSA_API void elsa_procrustes_gpa_fitted(const elsa_procrustes_gpa *g,
                                         const elsa_procrustes_set *s, int64_t i, double *out);

/* Frees *g and sets *g = NULL; NULL-safe. */
ELSA_API void elsa_procrustes_gpa_free(elsa_procrustes_gpa **g);

#ifdef __cplusplus
}
#endif
#endif
