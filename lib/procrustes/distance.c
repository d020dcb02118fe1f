/* elsa procrustes: Riemannian, full, partial, size-and-shape and RMS
 * distances (R shapes riemdist / procdist / ssriemdist). */
#include "procrustes/distance.h"

#include <math.h>
#include <string.h>
#include <strings.h>

#include "procrustes/procrustes_internal.h"

/* Below these, the arccos / difference-of-squares forms lose digits and the
 * residual is recomputed from the landmarks. */
#define RHO_DIRECT 1e-3
#define DS_DIRECT 1e-6

int elsa_procrustes_type_parse(const char *name)
{
    if (!name)
        return -1;
    if (!strcasecmp(name, "full"))
        return ELSA_PROCRUSTES_FULL;
    if (!strcasecmp(name, "partial"))
        return ELSA_PROCRUSTES_PARTIAL;
    if (!strcasecmp(name, "riemannian"))
        return ELSA_PROCRUSTES_RIEMANNIAN;
    if (!strcasecmp(name, "size-and-shape") || !strcasecmp(name, "sizeandshape"))
        return ELSA_PROCRUSTES_SIZE_AND_SHAPE;
    if (!strcasecmp(name, "rms"))
        return ELSA_PROCRUSTES_RMS;
    return -1;
}

const char *elsa_procrustes_type_name(int type)
{
    static const char *const names[] = {"full", "partial", "riemannian", "size-and-shape", "rms"};
    return type >= 0 && type <= ELSA_PROCRUSTES_RMS ? names[type] : "?";
}

static void centroid(int32_t k, int m, const double *X, double c[3])
{
    c[0] = c[1] = c[2] = 0;
    for (int32_t p = 0; p < k; p++)
        for (int a = 0; a < m; a++)
            c[a] += X[(int64_t)p * m + a];
    for (int a = 0; a < m; a++)
        c[a] /= k;
}

double elsa_procrustes_centroid_size(int32_t k, int m, const double *X)
{
    double c[3], ss = 0;
    centroid(k, m, X, c);
    for (int32_t p = 0; p < k; p++)
        for (int a = 0; a < m; a++) {
            double d = X[(int64_t)p * m + a] - c[a];
            ss += d * d;
        }
    return sqrt(ss);
}

static int check_config(elsa_context *ctx, int32_t k, int m, const double *X, const char *what)
{
    for (int64_t i = 0; i < (int64_t)k * m; i++)
        if (!isfinite(X[i]))
            return elsa_error(ctx, ELSA_EINPUT, "%s: landmark %lld: non-finite coordinate", what,
                              (long long)(i / m));
    if (!(elsa_procrustes_centroid_size(k, m, X) > 0))
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: all landmarks coincide (centroid size 0): no shape", what);
    return ELSA_OK;
}

int elsa_procrustes_preshape(elsa_context *ctx, int32_t k, int m, const double *X, double *Z)
{
    if (k < 2 || (m != 2 && m != 3))
        return elsa_error(ctx, ELSA_EUSAGE, "preshape: need k >= 2 landmarks in 2 or 3 dimensions");
    int rc = check_config(ctx, k, m, X, "preshape");
    if (rc)
        return rc;
    double c[3];
    centroid(k, m, X, c);
    double S = elsa_procrustes_centroid_size(k, m, X);
    for (int32_t p = 0; p < k; p++)
        for (int a = 0; a < m; a++)
            Z[(int64_t)p * m + a] = (X[(int64_t)p * m + a] - c[a]) / S;
    return ELSA_OK;
}

/* ||(X - cx) / sx - ((Y - cy) / sy) R||_F^2 for k x m row-major X, Y. */
static double residual_rows(int32_t k, int m, const double *X, const double *cx, double sx,
                            const double *Y, const double *cy, double sy, const double *R)
{
    double ss = 0;
    for (int32_t p = 0; p < k; p++) {
        double y[3];
        for (int a = 0; a < m; a++)
            y[a] = (Y[(int64_t)p * m + a] - cy[a]) / sy;
        for (int b = 0; b < m; b++) {
            double t = 0;
            for (int a = 0; a < m; a++)
                t += y[a] * R[a * m + b];
            double d = (X[(int64_t)p * m + b] - cx[b]) / sx - t;
            ss += d * d;
        }
    }
    return ss;
}

/* The distance from the signed singular-value sum sigma of the cross
 * product of the pre-shapes, the sizes, and (for the near-identical cases)
 * the exact residuals: res_pre = ||Z - W R||^2 of the pre-shapes and res_ss
 * = ||X_c - Y_c R||^2, computed only when asked through the callbacks'
 * results (pass NAN when not available). */
static double finish(elsa_procrustes_type type, int32_t k, double sigma, double sx, double sy,
                     double res_pre, double res_ss)
{
    double rho = acos(fmin(sigma, 1.0));
    if (rho < RHO_DIRECT && !isnan(res_pre))
        rho = 2 * asin(fmin(1.0, 0.5 * sqrt(res_pre)));
    switch (type) {
    case ELSA_PROCRUSTES_FULL: return sin(rho);
    case ELSA_PROCRUSTES_PARTIAL: return 2 * sin(0.5 * rho);
    case ELSA_PROCRUSTES_RIEMANNIAN: return rho;
    case ELSA_PROCRUSTES_SIZE_AND_SHAPE:
    case ELSA_PROCRUSTES_RMS: {
        double d2 = sx * sx + sy * sy - 2 * sx * sy * cos(rho);
        if (!isnan(res_ss) && d2 < DS_DIRECT * (sx * sx + sy * sy))
            d2 = res_ss;
        double d = sqrt(fabs(d2));
        return type == ELSA_PROCRUSTES_RMS ? d / sqrt((double)k) : d;
    }
    }
    return NAN;
}

/* Does this (type, sigma, sizes) need the direct residuals? */
static int needs_direct(elsa_procrustes_type type, double sigma, double sx, double sy)
{
    double rho = acos(fmin(sigma, 1.0));
    if (type == ELSA_PROCRUSTES_SIZE_AND_SHAPE || type == ELSA_PROCRUSTES_RMS)
        return sx * sx + sy * sy - 2 * sx * sy * cos(rho) < DS_DIRECT * (sx * sx + sy * sy);
    return rho < RHO_DIRECT;
}

static int check_type(elsa_context *ctx, int type)
{
    if (type < ELSA_PROCRUSTES_FULL || type > ELSA_PROCRUSTES_RMS)
        return elsa_error(ctx, ELSA_EUSAGE, "procrustes: unknown distance type %d", type);
    return ELSA_OK;
}

int elsa_procrustes_distance(elsa_context *ctx, elsa_procrustes_type type, int reflect,
                             int32_t k, int m, const double *X, const double *Y, double *d)
{
    int rc = check_type(ctx, (int)type);
    if (rc)
        return rc;
    if (k < 2 || (m != 2 && m != 3))
        return elsa_error(ctx, ELSA_EUSAGE,
                          "procrustes distance: need k >= 2 landmarks in 2 or 3 dimensions");
    if ((rc = check_config(ctx, k, m, X, "first configuration")) ||
        (rc = check_config(ctx, k, m, Y, "second configuration")))
        return rc;
    double cx[3], cy[3], M[9] = {0};
    centroid(k, m, X, cx);
    centroid(k, m, Y, cy);
    double sx = elsa_procrustes_centroid_size(k, m, X), sy = elsa_procrustes_centroid_size(k, m, Y);
    for (int32_t p = 0; p < k; p++)
        for (int a = 0; a < m; a++)
            for (int b = 0; b < m; b++)
                M[a * m + b] += (X[(int64_t)p * m + a] - cx[a]) * (Y[(int64_t)p * m + b] - cy[b]);
    for (int i = 0; i < m * m; i++)
        M[i] /= sx * sy;
    double sigma;
    if ((rc = elsa_procrustes_sv_sum(ctx, m, M, reflect, &sigma)))
        return rc;
    double res_pre = NAN, res_ss = NAN;
    if (needs_direct(type, sigma, sx, sy)) {
        double R[9];
        if ((rc = elsa_procrustes_rotation_fit(ctx, m, M, reflect, R)))
            return rc;
        res_pre = residual_rows(k, m, X, cx, sx, Y, cy, sy, R);
        res_ss = residual_rows(k, m, X, cx, 1.0, Y, cy, 1.0, R);
    }
    *d = finish(type, k, sigma, sx, sy, res_pre, res_ss);
    return ELSA_OK;
}

/* The same residuals on two rows of a set (coordinate-major, centred). */
static double residual_set(const elsa_procrustes_set *s, int64_t i, int64_t j, double si,
                           double sj, const double *R)
{
    const int m = s->m;
    const size_t k = (size_t)s->k;
    const double *X = s->data + (size_t)i * m * k, *Y = s->data + (size_t)j * m * k;
    double ss = 0;
    for (size_t p = 0; p < k; p++)
        for (int b = 0; b < m; b++) {
            double t = 0;
            for (int a = 0; a < m; a++)
                t += Y[a * k + p] * R[a * m + b];
            double dd = X[b * k + p] / si - t / sj;
            ss += dd * dd;
        }
    return ss;
}

int elsa_procrustes_distance_matrix(elsa_context *ctx, elsa_procrustes_set *s,
                                    elsa_procrustes_type type, int reflect, double *D)
{
    int rc = check_type(ctx, (int)type);
    if (rc || (rc = elsa_procrustes_set_gram(ctx, s)))
        return rc;
    const int64_t n = s->n;
    const int m = s->m;
    for (int64_t i = 0; i < n; i++) {
        D[i * n + i] = 0;
        for (int64_t j = i + 1; j < n; j++) {
            double C[9], sigma;
            pset_block(s, i, j, C);
            const double si = s->size[i], sj = s->size[j];
            for (int c = 0; c < m * m; c++)
                C[c] /= si * sj;
            if ((rc = elsa_procrustes_sv_sum(ctx, m, C, reflect, &sigma)))
                return elsa_error_prefix(ctx, "rows %lld and %lld: ", (long long)i,
                                         (long long)j);
            double res_pre = NAN, res_ss = NAN;
            if (needs_direct(type, sigma, si, sj)) {
                double R[9];
                if ((rc = elsa_procrustes_rotation_fit(ctx, m, C, reflect, R)))
                    return rc;
                res_pre = residual_set(s, i, j, si, sj, R);
                res_ss = residual_set(s, i, j, 1.0, 1.0, R);
            }
            D[i * n + j] = D[j * n + i] = finish(type, s->k, sigma, si, sj, res_pre, res_ss);
        }
    }
    return ELSA_OK;
}
