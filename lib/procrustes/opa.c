/* elsa procrustes: ordinary Procrustes analysis (R shapes procOPA). */
#include "procrustes/opa.h"

#include <math.h>
#include <string.h>

#include "procrustes/distance.h"
#include "procrustes/procrustes_internal.h"

int elsa_procrustes_opa(elsa_context *ctx, int32_t k, int m, const double *A, const double *B,
                        int scale, int reflect, elsa_procrustes_opa_result *res, double *Ahat,
                        double *Bhat)
{
    if (k < 2 || (m != 2 && m != 3))
        return elsa_error(ctx, ELSA_EUSAGE, "procrustes OPA: need k >= 2 landmarks in 2 or 3 "
                                            "dimensions");
    memset(res, 0, sizeof *res);
    double za[3] = {0, 0, 0}, zb[3] = {0, 0, 0};
    for (int64_t i = 0; i < (int64_t)k * m; i++)
        if (!isfinite(A[i]) || !isfinite(B[i]))
            return elsa_error(ctx, ELSA_EINPUT, "procrustes OPA: landmark %lld: non-finite "
                              "coordinate", (long long)(i / m));
    for (int32_t p = 0; p < k; p++)
        for (int a = 0; a < m; a++) {
            za[a] += A[(int64_t)p * m + a];
            zb[a] += B[(int64_t)p * m + a];
        }
    for (int a = 0; a < m; a++) {
        za[a] /= k;
        zb[a] /= k;
    }
    double M[9] = {0}, sa2 = 0, sb2 = 0;
    for (int32_t p = 0; p < k; p++) {
        const double *x = A + (int64_t)p * m, *y = B + (int64_t)p * m;
        for (int a = 0; a < m; a++) {
            sa2 += (x[a] - za[a]) * (x[a] - za[a]);
            sb2 += (y[a] - zb[a]) * (y[a] - zb[a]);
            for (int b = 0; b < m; b++)
                M[a * m + b] += (x[a] - za[a]) * (y[b] - zb[b]);
        }
    }
    if (!(sa2 > 0) || !(sb2 > 0))
        return elsa_error(ctx, ELSA_EINPUT, "procrustes OPA: all landmarks of %s coincide "
                          "(centroid size 0)", sa2 > 0 ? "B" : "A");
    int rc = elsa_procrustes_rotation_fit(ctx, m, M, reflect, res->R);
    if (rc)
        return rc;
    double sigma;
    if ((rc = elsa_procrustes_sv_sum(ctx, m, M, reflect, &sigma)))
        return rc;
    const double sa = sqrt(sa2), sb = sqrt(sb2);
    /* R: fos = cos(riemdist(A, B)) S(A) / S(B), i.e. the signed sum clamped
     * at 1 (riemdist is 0 for identical input); fos.REFLECT = trace / S(B)^2. */
    double cosrho = fmin(sigma / (sa * sb), 1.0);
    res->s = !scale ? 1.0 : reflect ? sigma / sb2 : cosrho * sa / sb;
    /* rho through the residual of the pre-shapes when small (see distance.h). */
    double oss = 0, pre = 0;
    for (int32_t p = 0; p < k; p++) {
        const double *x = A + (int64_t)p * m, *y = B + (int64_t)p * m;
        for (int b = 0; b < m; b++) {
            double t = 0;
            for (int a = 0; a < m; a++)
                t += (y[a] - zb[a]) * res->R[a * m + b];
            double ah = x[b] - za[b], bh = res->s * t;
            oss += (ah - bh) * (ah - bh);
            pre += (ah / sa - t / sb) * (ah / sa - t / sb);
            if (Ahat)
                Ahat[(int64_t)p * m + b] = ah;
            if (Bhat)
                Bhat[(int64_t)p * m + b] = bh;
        }
    }
    res->rho = acos(cosrho);
    if (res->rho < 1e-3)
        res->rho = 2 * asin(fmin(1.0, 0.5 * sqrt(pre)));
    res->OSS = oss;
    res->rmsd = sqrt(oss / k);
    return ELSA_OK;
}
