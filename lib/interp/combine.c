/* elsa interp: weighted combinations of lengths and bending angles. */
#include "interp/combine.h"

#include <math.h>
#include <string.h>

#include "mesh/geometry.h"
#include "mesh/rigid.h"

double elsa_interp_unwrap(double a, double ref)
{
    /* the common case exactly, and without remainder(), which is slow in
     * the hot loops that call this (a PCA's bending pass) */
    if (fabs(a - ref) <= M_PI)
        return a;
    return ref + remainder(a - ref, 2 * M_PI);
}

int elsa_interp_combine(elsa_context *ctx, int32_t E, int K, const double *const *L,
                        const double *const *beta, const double *w, int squared, double *Lout,
                        double *beta_out, elsa_combine_info *info)
{
    if (K < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "combine: no inputs");
    double sum = 0;
    for (int k = 0; k < K; k++) {
        if (!isfinite(w[k]))
            return elsa_error(ctx, ELSA_EUSAGE, "combine: weight %d is not finite", k);
        sum += w[k];
    }
    if (fabs(sum - 1) > 1e-9)
        return elsa_error(ctx, ELSA_EUSAGE, "combine: weights sum to %.12g, not 1", sum);
    elsa_combine_info in = {0, 0, -1};
    for (int32_t e = 0; e < E; e++) {
        double s = 0;
        for (int k = 0; k < K; k++)
            s += w[k] * (squared ? L[k][e] * L[k][e] : L[k][e]);
        Lout[e] = squared ? (s > 0 ? sqrt(s) : NAN) : s;
        if (!(s > 0)) {
            if (in.first_nonpositive < 0)
                in.first_nonpositive = e;
            in.nonpositive++;
        }
        if (!beta || !beta_out)
            continue;
        double ref = beta[0][e];
        if (isnan(ref)) {
            beta_out[e] = NAN;
            continue;
        }
        double b = 0;
        for (int k = 0; k < K; k++) {
            double a = elsa_interp_unwrap(beta[k][e], ref);
            in.unwrapped += fabs(a - beta[k][e]) > 1e-12;
            b += w[k] * a;
        }
        b = remainder(b, 2 * M_PI);
        beta_out[e] = b <= -M_PI ? b + 2 * M_PI : b;
    }
    if (info)
        *info = in;
    return ELSA_OK;
}

int elsa_interp_blend_positions(elsa_context *ctx, int32_t V, int K, const double *const *X,
                                const double *w, double *Xout)
{
    const size_t n3 = 3 * (size_t)V;
    double *Y = elsa_malloc(ctx, n3, sizeof(double));
    if (!Y)
        return ELSA_ENOMEM;
    for (size_t c = 0; c < n3; c++)
        Xout[c] = w[0] * X[0][c];
    int rc = ELSA_OK;
    for (int k = 1; k < K && !rc; k++) {
        memcpy(Y, X[k], n3 * sizeof(double));
        rc = elsa_rigid_align(ctx, V, Y, X[0], NULL);
        for (size_t c = 0; !rc && c < n3; c++)
            Xout[c] += w[k] * Y[c];
    }
    elsa_free(Y);
    return rc;
}

int elsa_interp_combine_meshes(elsa_context *ctx, const elsa_topology *t, int K,
                               const double *const *X, const double *w, int squared, double *L,
                               double *beta, double *Xref)
{
    if (K < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "combine: no inputs");
    const size_t E = (size_t)t->E, Kz = (size_t)K;
    double *Lk = elsa_malloc(ctx, Kz * E, sizeof(double));
    double *bk = elsa_malloc(ctx, Kz * E, sizeof(double));
    const double **Lp = elsa_malloc(ctx, Kz, sizeof *Lp), **bp = elsa_malloc(ctx, Kz, sizeof *bp);
    double *equal = w ? NULL : elsa_malloc(ctx, Kz, sizeof(double));
    int rc = Lk && bk && Lp && bp && (w || equal) ? ELSA_OK : ELSA_ENOMEM;
    for (int k = 0; !rc && k < K; k++) {
        elsa_mesh_edge_lengths(t, X[k], Lk + k * E);
        elsa_mesh_bending_angles(t, X[k], bk + k * E);
        Lp[k] = Lk + k * E;
        bp[k] = bk + k * E;
        if (equal)
            equal[k] = 1.0 / K;
    }
    const double *wk = w ? w : equal;
    if (!rc)
        rc = elsa_interp_combine(ctx, t->E, K, Lp, bp, wk, squared, L, beta, NULL);
    if (!rc && Xref)
        rc = elsa_interp_blend_positions(ctx, t->V, K, X, wk, Xref);
    elsa_free(Lk);
    elsa_free(bk);
    elsa_free(Lp);
    elsa_free(bp);
    elsa_free(equal);
    return rc;
}
