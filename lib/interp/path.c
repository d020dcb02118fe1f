/* elsa interp: paths in weight space. */
#include "interp/path.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int elsa_interp_path_alloc(elsa_context *ctx, int32_t n, int32_t K, elsa_interp_path **out)
{
    if (n < 1 || K < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "path: %d frames of %d weights", n, K);
    elsa_interp_path *p = elsa_malloc(ctx, 1, sizeof *p);
    if (!p)
        return ELSA_ENOMEM;
    p->w = elsa_malloc(ctx, (size_t)n * (size_t)K, sizeof(double));
    if (!p->w) {
        elsa_free(p);
        return ELSA_ENOMEM;
    }
    p->n = n;
    p->K = K;
    *out = p;
    return ELSA_OK;
}

void elsa_interp_path_free(elsa_interp_path **p)
{
    if (!p || !*p)
        return;
    elsa_free((*p)->w);
    elsa_free(*p);
    *p = NULL;
}

/* Makes a row sum to 1 exactly (to rounding) by spreading the defect. */
static void renormalise(double *w, int K)
{
    double s = 0;
    for (int k = 0; k < K; k++)
        s += w[k];
    double d = (s - 1) / K;
    for (int k = 0; k < K; k++)
        w[k] -= d;
}

int elsa_interp_path_linear(elsa_context *ctx, int32_t n, double t0, double t1,
                            elsa_interp_path **out)
{
    if (!isfinite(t0) || !isfinite(t1))
        return elsa_error(ctx, ELSA_EUSAGE, "linear path: t range %g..%g is not finite", t0, t1);
    int rc = elsa_interp_path_alloc(ctx, n, 2, out);
    if (rc)
        return rc;
    for (int32_t i = 0; i < n; i++) {
        /* exact ends: t0 at frame 0, t1 at frame n - 1 */
        double t = n == 1 ? t0 : (i == n - 1 ? t1 : t0 + (t1 - t0) * i / (n - 1));
        (*out)->w[2 * i] = 1 - t;
        (*out)->w[2 * i + 1] = t;
    }
    return ELSA_OK;
}

void elsa_interp_bilinear_weights(double u, double v, double w[4])
{
    w[0] = (1 - u) * (1 - v);
    w[1] = u * (1 - v);
    w[2] = (1 - u) * v;
    w[3] = u * v;
}

int elsa_interp_path_bilinear(elsa_context *ctx, int32_t n, double cu, double cv, double r,
                              double phase, elsa_interp_path **out)
{
    if (!isfinite(cu) || !isfinite(cv) || !isfinite(r) || r < 0 || !isfinite(phase))
        return elsa_error(ctx, ELSA_EUSAGE,
                          "bilinear path: circle centre (%g, %g) radius %g phase %g: need finite "
                          "values and radius >= 0", cu, cv, r, phase);
    int rc = elsa_interp_path_alloc(ctx, n, 4, out);
    if (rc)
        return rc;
    for (int32_t i = 0; i < n; i++) {
        double phi = phase + 2 * M_PI * i / n;
        double *w = (*out)->w + 4 * i;
        elsa_interp_bilinear_weights(cu + r * cos(phi), cv + r * sin(phi), w);
        renormalise(w, 4);
    }
    return ELSA_OK;
}

void elsa_interp_spline_point(int32_t m, const double *P, double s, double w[3])
{
    double fl = floor(s);
    double t = s - fl;
    int32_t j = (int32_t)fmod(fl, (double)m);
    if (j < 0)
        j += m;
    const double *p0 = P + 3 * ((j + m - 1) % m), *p1 = P + 3 * j, *p2 = P + 3 * ((j + 1) % m),
                 *p3 = P + 3 * ((j + 2) % m);
    /* uniform Catmull-Rom basis: the four blend weights sum to 1 */
    double t2 = t * t, t3 = t2 * t;
    double b0 = 0.5 * (-t + 2 * t2 - t3), b1 = 0.5 * (2 - 5 * t2 + 3 * t3),
           b2 = 0.5 * (t + 4 * t2 - 3 * t3), b3 = 0.5 * (-t2 + t3);
    for (int k = 0; k < 3; k++)
        w[k] = b0 * p0[k] + b1 * p1[k] + b2 * p2[k] + b3 * p3[k];
}

int elsa_interp_path_spline(elsa_context *ctx, int32_t n, int32_t m, const double *P,
                            elsa_interp_path **out)
{
    if (m < 3)
        return elsa_error(ctx, ELSA_EUSAGE,
                          "spline path: %d through-point%s, a closed spline needs at least 3", m,
                          m == 1 ? "" : "s");
    for (int32_t j = 0; j < m; j++) {
        const double *p = P + 3 * j;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
            return elsa_error(ctx, ELSA_EUSAGE, "spline path: through-point %d is not finite",
                              j + 1);
        double s = p[0] + p[1] + p[2];
        if (fabs(s - 1) > 1e-9)
            return elsa_error(ctx, ELSA_EUSAGE,
                              "spline path: through-point %d (%g, %g, %g) sums to %.12g, not 1",
                              j + 1, p[0], p[1], p[2], s);
    }
    int rc = elsa_interp_path_alloc(ctx, n, 3, out);
    if (rc)
        return rc;
    for (int32_t i = 0; i < n; i++) {
        double *w = (*out)->w + 3 * i;
        elsa_interp_spline_point(m, P, (double)m * i / n, w);
        renormalise(w, 3);
    }
    return ELSA_OK;
}

int elsa_interp_path_check(elsa_context *ctx, const elsa_interp_path *p, double tol)
{
    for (int32_t i = 0; i < p->n; i++) {
        double s = 0;
        for (int32_t k = 0; k < p->K; k++) {
            double w = p->w[(size_t)p->K * i + k];
            if (!isfinite(w))
                return elsa_error(ctx, ELSA_EUSAGE, "frame %d: weight %d is not finite", i, k + 1);
            s += w;
        }
        if (fabs(s - 1) > tol)
            return elsa_error(ctx, ELSA_EUSAGE, "frame %d: weights sum to %.12g, not 1", i, s);
    }
    return ELSA_OK;
}

/* ---- CSV ----------------------------------------------------------------- */

/* Parses one line into up to cap numbers; returns the field count, or -1
 * with *bad pointing at the first non-number field (its text in badtext). */
static int parse_row(char *line, double *v, int cap, char *badtext, size_t badsize)
{
    int n = 0;
    char *p = line;
    for (;;) {
        char *comma = strchr(p, ',');
        if (comma)
            *comma = '\0';
        while (isspace((unsigned char)*p))
            p++;
        char *end = p + strlen(p);
        while (end > p && isspace((unsigned char)end[-1]))
            *--end = '\0';
        char *stop;
        errno = 0;
        double x = strtod(p, &stop);
        if (stop == p || *stop != '\0') {
            snprintf(badtext, badsize, "%s", p);
            return -1;
        }
        if (n < cap)
            v[n] = x;
        n++;
        if (!comma)
            break;
        p = comma + 1;
    }
    return n;
}

int elsa_interp_path_csv(elsa_context *ctx, const char *path, int32_t K, elsa_interp_path **out)
{
    if (K < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "weights table: K = %d", K);
    FILE *f = fopen(path, "r");
    if (!f)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    int rc = ELSA_OK;
    size_t cap = 64, n = 0;
    double *rows = elsa_malloc(ctx, cap * (size_t)K, sizeof(double));
    double *v = elsa_malloc(ctx, (size_t)K + 1, sizeof(double));
    char *line = NULL, bad[64];
    size_t linecap = 0;
    long lineno = 0;
    int seen_content = 0;
    if (!rows || !v)
        rc = ELSA_ENOMEM;
    ssize_t got;
    while (!rc && (got = getline(&line, &linecap, f)) > 0) {
        lineno++;
        size_t len = strlen(line);
        if (len != (size_t)got || got > (1 << 20)) {
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: %s", path, lineno,
                            len != (size_t)got ? "holds a NUL byte" : "longer than 1 MiB");
            break;
        }
        while (len && (line[len - 1] == '\n' || line[len - 1] == '\r'))
            line[--len] = '\0';
        char *s = line;
        while (isspace((unsigned char)*s))
            s++;
        if (*s == '\0' || *s == '#')
            continue;
        int first = !seen_content;
        seen_content = 1;
        int m = parse_row(s, v, K + 1, bad, sizeof bad);
        if (m < 0) {
            if (first) /* a header row */
                continue;
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: '%s' is not a number", path,
                            lineno, bad);
            break;
        }
        if (m != K) {
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: %d weight%s, expected %d (one per "
                            "input mesh)", path, lineno, m, m == 1 ? "" : "s", K);
            break;
        }
        double sum = 0;
        for (int k = 0; k < K && !rc; k++) {
            if (!isfinite(v[k]))
                rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: weight %d is not finite", path,
                                lineno, k + 1);
            sum += v[k];
        }
        if (!rc && fabs(sum - 1) > 1e-6)
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: weights sum to %.9g, not 1", path,
                            lineno, sum);
        if (rc)
            break;
        if (n == cap) {
            double *r2 = elsa_realloc(ctx, rows, 2 * cap * (size_t)K, sizeof(double));
            if (!r2) {
                rc = ELSA_ENOMEM;
                break;
            }
            rows = r2;
            cap *= 2;
        }
        renormalise(v, K);
        memcpy(rows + n * (size_t)K, v, sizeof(double) * (size_t)K);
        n++;
    }
    if (!rc && ferror(f))
        rc = elsa_error(ctx, ELSA_EIO, "%s: read error", path);
    if (!rc && n == 0)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: no rows of weights", path);
    if (!rc && n > INT32_MAX)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: too many rows", path);
    free(line);
    fclose(f);
    elsa_free(v);
    if (!rc)
        rc = elsa_interp_path_alloc(ctx, (int32_t)n, K, out);
    if (!rc)
        memcpy((*out)->w, rows, sizeof(double) * n * (size_t)K);
    elsa_free(rows);
    return rc;
}
