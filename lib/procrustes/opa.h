/* elsa procrustes: ordinary Procrustes analysis, fitting B onto A (Dryden &
 * Mardia section 7.1; R shapes procOPA(A, B, scale, reflect)).
 * Conventions in procrustes/set.h: rows are points, the fit is B_c R s.
 *
 *   R    the rotation (det +1; or orthogonal with reflect) minimising
 *        ||A_c - B_c R||: with A_c^T B_c = U D V^T, R = V diag(1, .., e) U^T;
 *   s    1 without scaling; with scaling R's choice
 *        s = cos(rho(A, B)) S(A) / S(B)  (= sigma S(A) / S(B)),
 *        with reflect s = (sum of the singular values of B_c^T A_c) / S(B)^2;
 *   Ahat = A_c, Bhat = s B_c R, OSS = ||Ahat - Bhat||_F^2, rmsd = sqrt(OSS / k).
 * rmsd without scaling is the aligned RMS distance (see distance.h).
 */
#ifndef ELSA_PROCRUSTES_OPA_H
#define ELSA_PROCRUSTES_OPA_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_procrustes_opa_result {
    double R[9];    /* m x m row-major (the first m * m entries) */
    double s;       /* scale applied to B */
    double OSS;     /* ordinary Procrustes sum of squares */
    double rmsd;    /* sqrt(OSS / k) */
    double rho;     /* Riemannian distance between A and B (with reflect as given) */
} elsa_procrustes_opa_result;

/* Fits B onto A (both k x m, k >= 2, m = 2 or 3).  Ahat, Bhat (k x m, may be
 * NULL) receive the centred A and the fitted B.  Errors: ELSA_EUSAGE,
 * ELSA_EINPUT (zero size, non-finite), ELSA_ENUMERIC. */
ELSA_API int elsa_procrustes_opa(elsa_context *ctx, int32_t k, int m, const double *A,
                                 const double *B, int scale, int reflect,
                                 elsa_procrustes_opa_result *res, double *Ahat, double *Bhat);

#ifdef __cplusplus
}
#endif
#endif
