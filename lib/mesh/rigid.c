/* elsa mesh: rigid alignment and nearest rotations via LAPACK's SVD. */
#include "mesh/rigid.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

/* R = U diag(1, 1, det(U V^T)) V^T for the SVD A = U S V^T. */
int elsa_nearest_rotation(elsa_context *ctx, const double A[9], double R[9])
{
    double a[9], s[3], u[9], vt[9], superb[2];
    memcpy(a, A, sizeof a);
    lapack_int info = LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', 3, 3, a, 3, s, u, 3, vt, 3, superb);
    if (info != 0 || !(s[0] > 0))
        return elsa_error(ctx, ELSA_ENUMERIC, "nearest rotation: SVD failed (info %d)", (int)info);
    double d = (u[0] * (u[4] * u[8] - u[5] * u[7]) - u[1] * (u[3] * u[8] - u[5] * u[6]) +
                u[2] * (u[3] * u[7] - u[4] * u[6])) *
               (vt[0] * (vt[4] * vt[8] - vt[5] * vt[7]) - vt[1] * (vt[3] * vt[8] - vt[5] * vt[6]) +
                vt[2] * (vt[3] * vt[7] - vt[4] * vt[6]));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[3 * i + j] = u[3 * i] * vt[j] + u[3 * i + 1] * vt[3 + j] +
                           (d < 0 ? -1.0 : 1.0) * u[3 * i + 2] * vt[6 + j];
    return ELSA_OK;
}

int elsa_rigid_fit(elsa_context *ctx, int32_t V, const double *X, const double *Y,
                   const double *w, double R[9], double t[3])
{
    double W = 0, cx[3] = {0, 0, 0}, cy[3] = {0, 0, 0};
    for (int32_t i = 0; i < V; i++) {
        double wi = w ? w[i] : 1.0;
        W += wi;
        for (int k = 0; k < 3; k++) {
            cx[k] += wi * X[3 * i + k];
            cy[k] += wi * Y[3 * i + k];
        }
    }
    if (V < 1 || !(W > 0))
        return elsa_error(ctx, ELSA_EINPUT, "rigid fit: no points (or zero weights)");
    for (int k = 0; k < 3; k++) {
        cx[k] /= W;
        cy[k] /= W;
    }
    /* H = sum w (y - cy)(x - cx)^T; R is the nearest rotation to H. */
    double H[9] = {0};
    for (int32_t i = 0; i < V; i++) {
        double wi = w ? w[i] : 1.0;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                H[3 * a + b] += wi * (Y[3 * i + a] - cy[a]) * (X[3 * i + b] - cx[b]);
    }
    double scale = fabs(H[0]) + fabs(H[4]) + fabs(H[8]) + 1e-300;
    for (int k = 0; k < 9; k++)
        H[k] /= scale;
    static const double ident[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (V == 1 || elsa_nearest_rotation(NULL, H, R))
        memcpy(R, ident, sizeof ident); /* one point (or all coincident): translation only */
    for (int a = 0; a < 3; a++)
        t[a] = cy[a] - (R[3 * a] * cx[0] + R[3 * a + 1] * cx[1] + R[3 * a + 2] * cx[2]);
    (void)ctx;
    return ELSA_OK;
}

void elsa_rigid_apply(int32_t V, double *X, const double R[9], const double t[3])
{
    for (int32_t i = 0; i < V; i++) {
        double *x = X + 3 * i, y[3];
        for (int a = 0; a < 3; a++)
            y[a] = R[3 * a] * x[0] + R[3 * a + 1] * x[1] + R[3 * a + 2] * x[2] + t[a];
        memcpy(x, y, sizeof y);
    }
}

int elsa_rigid_align(elsa_context *ctx, int32_t V, double *X, const double *Y, double *rms)
{
    double R[9], t[3];
    int rc = elsa_rigid_fit(ctx, V, X, Y, NULL, R, t);
    if (rc)
        return rc;
    elsa_rigid_apply(V, X, R, t);
    if (rms) {
        double s = 0;
        for (int32_t i = 0; i < 3 * V; i++)
            s += (X[i] - Y[i]) * (X[i] - Y[i]);
        *rms = sqrt(s / V);
    }
    return ELSA_OK;
}
