/* elsa procrustes: shape distances between configurations (Dryden & Mardia
 * ch. 3-4; R shapes riemdist, procdist, ssriemdist).  Conventions in
 * procrustes/set.h.
 *
 * For configurations X, Y (k x m) with pre-shapes Z, W (centred, unit
 * centroid size), let s1 >= .. >= sm be the singular values of Z^T W and
 * sigma = s1 + .. + s(m-1) + e sm with e = -1 when det(Z^T W) < 0 and
 * reflections are not allowed, else e = +1.  Then
 *   Riemannian      rho   = arccos(min(sigma, 1))          in [0, pi/2]
 *   full            d_F   = sin(rho)
 *   partial         d_P   = 2 sin(rho / 2) = sqrt(2 (1 - cos rho))
 *   size-and-shape  d_S   = sqrt(S_X^2 + S_Y^2 - 2 S_X S_Y cos rho)
 *                         = min over rotations R of ||X_c - Y_c R||_F
 *   rms             d_S / sqrt(k): the RMS distance between corresponding
 *                   landmarks after the best rigid (rotation + translation,
 *                   no scaling) alignment; the measure the paper plots.
 * These are exactly R's riemdist / procdist(type = "full", "partial",
 * "Riemannian", "sizeandshape"), to rounding.  Where arccos and the
 * difference of squares lose digits (near-identical shapes: rho < 1e-3, or
 * d_S^2 below 1e-6 (S_X^2 + S_Y^2)), elsa recomputes the residual
 * ||Z - W R|| (or ||X_c - Y_c R||) directly from the landmarks, so that
 * identical shapes give 0 to rounding rather than R's ~1e-8.
 */
#ifndef ELSA_PROCRUSTES_DISTANCE_H
#define ELSA_PROCRUSTES_DISTANCE_H

#include "procrustes/set.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum elsa_procrustes_type {
    ELSA_PROCRUSTES_FULL = 0,           /* sin(rho) (R procdist default) */
    ELSA_PROCRUSTES_PARTIAL = 1,        /* 2 sin(rho / 2) */
    ELSA_PROCRUSTES_RIEMANNIAN = 2,     /* rho */
    ELSA_PROCRUSTES_SIZE_AND_SHAPE = 3, /* d_S */
    ELSA_PROCRUSTES_RMS = 4             /* d_S / sqrt(k) */
} elsa_procrustes_type;

/* Parses "full", "partial", "riemannian", "size-and-shape" (also
 * "sizeandshape", "Riemannian") or "rms"; -1 when unknown. */
ELSA_API int elsa_procrustes_type_parse(const char *name);
/* The canonical name of a type ("full", ...; "?" when invalid). */
ELSA_API const char *elsa_procrustes_type_name(int type);

/* Centroid size of X (k x m): ||X - mean||_F.  Needs no allocation. */
ELSA_API double elsa_procrustes_centroid_size(int32_t k, int m, const double *X);

/* The pre-shape of X in Z (both k x m): centred and divided by the centroid
 * size.  Errors: ELSA_EUSAGE k < 2 or m not 2 or 3, ELSA_EINPUT when X has
 * zero size or a non-finite coordinate. */
ELSA_API int elsa_procrustes_preshape(elsa_context *ctx, int32_t k, int m, const double *X,
                                      double *Z);

/* The distance of the given type between X and Y (k x m each; k >= 2,
 * m = 2 or 3).  Errors: ELSA_EUSAGE (sizes, type), ELSA_EINPUT (zero size,
 * non-finite), ELSA_ENUMERIC (SVD failure).  Memory O(1). */
ELSA_API int elsa_procrustes_distance(elsa_context *ctx, elsa_procrustes_type type, int reflect,
                                      int32_t k, int m, const double *X, const double *Y,
                                      double *d);

/* All pairwise distances of the set into D (n x n row-major, symmetric,
 * zero diagonal).  The cross products come from one (n m) x (n m) BLAS
 * product, so the cost is O(n^2 m^2 k) flops and O(n^2 m^2) extra memory:
 * that product is cached in s (filled on the first call, hence the
 * non-const s; not thread-safe to share s, see procrustes/set.h).  Every row
 * must have been put.  Errors: ELSA_EUSAGE (a row not put, unknown type),
 * ELSA_ENUMERIC (SVD failure), ELSA_ENOMEM. */
ELSA_API int elsa_procrustes_distance_matrix(elsa_context *ctx, elsa_procrustes_set *s,
                                             elsa_procrustes_type type, int reflect, double *D);

#ifdef __cplusplus
}
#endif
#endif
