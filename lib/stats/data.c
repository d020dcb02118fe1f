/* elsa stats: the selected rows, spilled once, and their centred Gram matrix. */
#include "stats/data.h"

#include <cblas.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct elsa_stats_data {
    int64_t n;
    int32_t E;
    int scale_normalise;
    int64_t *rows;
    double *mean;
    double *scale;
    int fd;                /* the spill: n x E doubles, row-major; unlinked */
    int32_t stripe_cols;
    double seconds_read;
};

elsa_stats_data_options elsa_stats_data_options_default(void)
{
    elsa_stats_data_options o;
    memset(&o, 0, sizeof o);
    o.block_bytes = (int64_t)4 << 20;
    o.stripe_bytes = (int64_t)8 << 20;
    return o;
}

void elsa_stats_data_free(elsa_stats_data **d)
{
    if (!d || !*d)
        return;
    if ((*d)->fd >= 0)
        close((*d)->fd);
    elsa_free((*d)->rows);
    elsa_free((*d)->mean);
    elsa_free((*d)->scale);
    elsa_free(*d);
    *d = NULL;
}

int64_t elsa_stats_data_n(const elsa_stats_data *d) { return d->n; }
int32_t elsa_stats_data_E(const elsa_stats_data *d) { return d->E; }
const double *elsa_stats_data_mean(const elsa_stats_data *d) { return d->mean; }
const double *elsa_stats_data_scale(const elsa_stats_data *d) { return d->scale; }
const int64_t *elsa_stats_data_rows(const elsa_stats_data *d) { return d->rows; }
int elsa_stats_data_scale_normalised(const elsa_stats_data *d) { return d->scale_normalise; }
int32_t elsa_stats_data_stripe_width(const elsa_stats_data *d) { return d->stripe_cols; }
double elsa_stats_data_seconds_read(const elsa_stats_data *d) { return d->seconds_read; }

static int full_pwrite(int fd, const void *buf, size_t len, off_t off)
{
    const char *p = buf;
    while (len) {
        ssize_t w = pwrite(fd, p, len, off);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return -1;
        p += w;
        len -= (size_t)w;
        off += w;
    }
    return 0;
}

static int full_pread(int fd, void *buf, size_t len, off_t off)
{
    char *p = buf;
    while (len) {
        ssize_t r = pread(fd, p, len, off);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            return -1;
        p += r;
        len -= (size_t)r;
        off += r;
    }
    return 0;
}

/* A new data object with its spill file open (unlinked at once). */
static int data_begin(elsa_context *ctx, int64_t n, int32_t E,
                      const elsa_stats_data_options *opts, elsa_stats_data **out)
{
    if (n < 1 || E < 1)
        return elsa_error(ctx, ELSA_EINPUT, "no data: %lld rows of %d lengths", (long long)n, E);
    elsa_stats_data *d = elsa_malloc(ctx, 1, sizeof *d);
    if (!d)
        return ELSA_ENOMEM;
    d->fd = -1;
    d->n = n;
    d->E = E;
    d->scale_normalise = opts->scale_normalise;
    d->rows = elsa_malloc(ctx, (size_t)n, sizeof *d->rows);
    d->mean = elsa_malloc(ctx, (size_t)E, sizeof *d->mean);
    d->scale = elsa_malloc(ctx, (size_t)n, sizeof *d->scale);
    if (!d->rows || !d->mean || !d->scale) {
        elsa_stats_data_free(&d);
        return ELSA_ENOMEM;
    }
    int64_t sb = opts->stripe_bytes > 0 ? opts->stripe_bytes : (int64_t)8 << 20;
    int64_t w = sb / (8 * n);
    if (w < 256)
        w = 256;
    if (w > E)
        w = E;
    d->stripe_cols = (int32_t)w;
    const char *dir = opts->spill_dir;
    if (!dir || !dir[0])
        dir = getenv("TMPDIR");
    if (!dir || !dir[0])
        dir = "/tmp";
    char path[4096];
    if (snprintf(path, sizeof path, "%s/.elsa-stats-spill-XXXXXX", dir) >= (int)sizeof path) {
        elsa_stats_data_free(&d);
        return elsa_error(ctx, ELSA_EIO, "%s: spill folder name too long", dir);
    }
    d->fd = mkstemp(path);
    if (d->fd < 0) {
        int err = errno;
        elsa_stats_data_free(&d);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot create the spill file: %s", dir,
                          strerror(err));
    }
    unlink(path);
    *out = d;
    return ELSA_OK;
}

/* Scales, checks and sums a block of rows, then appends it to the spill. */
static int data_put(elsa_context *ctx, elsa_stats_data *d, int64_t i0, int64_t count,
                    double *X, double *sum, const char *where)
{
    const int32_t E = d->E;
    for (int64_t r = 0; r < count; r++) {
        double *x = X + r * E, total = 0;
        for (int32_t e = 0; e < E; e++) {
            if (!(x[e] > 0) || !isfinite(x[e]))
                return elsa_error(ctx, ELSA_EINPUT, "%srow %lld: edge %d has length %g (not "
                                  "positive and finite)", where, (long long)d->rows[i0 + r], e,
                                  x[e]);
            total += x[e];
        }
        d->scale[i0 + r] = d->scale_normalise ? total : 1.0;
        if (d->scale_normalise)
            for (int32_t e = 0; e < E; e++)
                x[e] /= total;
        for (int32_t e = 0; e < E; e++)
            sum[e] += x[e];
    }
    if (full_pwrite(d->fd, X, sizeof(double) * (size_t)(count * E),
                    (off_t)(i0 * E) * (off_t)sizeof(double)))
        return elsa_error(ctx, ELSA_EIO, "cannot write the spill file: %s", strerror(errno));
    return ELSA_OK;
}

int elsa_stats_data_load(elsa_context *ctx, const elsa_store *s, const elsa_stats_selection *sel,
                         const elsa_stats_data_options *opts, elsa_stats_data **out)
{
    elsa_stats_data_options dflt = elsa_stats_data_options_default();
    if (!opts)
        opts = &dflt;
    const double t0 = elsa_now();
    const int32_t E = elsa_store_E(s);
    elsa_stats_data *d = NULL;
    int rc = data_begin(ctx, sel->n, E, opts, &d);
    if (rc)
        return rc;
    memcpy(d->rows, sel->rows, sizeof(int64_t) * (size_t)sel->n);
    int64_t bb = opts->block_bytes > 0 ? opts->block_bytes : (int64_t)4 << 20;
    int64_t b = bb / (8 * (int64_t)E);
    if (b < 1)
        b = 1;
    if (b > sel->n)
        b = sel->n;
    double *X = elsa_malloc(ctx, (size_t)(b * E), sizeof *X);
    double *sum = elsa_malloc(ctx, (size_t)E, sizeof *sum);
    rc = X && sum ? ELSA_OK : ELSA_ENOMEM;
    char where[300];
    snprintf(where, sizeof where, "%s: ", elsa_store_path(s));
    for (int64_t i = 0; i < sel->n && !rc;) {
        /* a run of consecutive store rows, at most b long */
        int64_t cnt = 1;
        while (i + cnt < sel->n && cnt < b && sel->rows[i + cnt] == sel->rows[i] + cnt)
            cnt++;
        rc = elsa_store_rows(ctx, s, ELSA_STORE_LENGTHS, sel->rows[i], cnt, X);
        if (!rc)
            rc = data_put(ctx, d, i, cnt, X, sum, where);
        i += cnt;
    }
    if (!rc)
        for (int32_t e = 0; e < E; e++)
            d->mean[e] = sum[e] / (double)d->n;
    elsa_free(X);
    elsa_free(sum);
    if (rc) {
        elsa_stats_data_free(&d);
        return rc;
    }
    d->seconds_read = elsa_now() - t0;
    *out = d;
    return ELSA_OK;
}

int elsa_stats_data_from_matrix(elsa_context *ctx, int64_t n, int32_t E, const double *X,
                                const elsa_stats_data_options *opts, elsa_stats_data **out)
{
    elsa_stats_data_options dflt = elsa_stats_data_options_default();
    if (!opts)
        opts = &dflt;
    const double t0 = elsa_now();
    elsa_stats_data *d = NULL;
    int rc = data_begin(ctx, n, E, opts, &d);
    if (rc)
        return rc;
    for (int64_t i = 0; i < n; i++)
        d->rows[i] = i;
    double *row = elsa_malloc(ctx, (size_t)E, sizeof *row);
    double *sum = elsa_malloc(ctx, (size_t)E, sizeof *sum);
    rc = row && sum ? ELSA_OK : ELSA_ENOMEM;
    for (int64_t i = 0; i < n && !rc; i++) {
        memcpy(row, X + i * E, sizeof(double) * (size_t)E);
        rc = data_put(ctx, d, i, 1, row, sum, "");
    }
    if (!rc)
        for (int32_t e = 0; e < E; e++)
            d->mean[e] = sum[e] / (double)n;
    elsa_free(row);
    elsa_free(sum);
    if (rc) {
        elsa_stats_data_free(&d);
        return rc;
    }
    d->seconds_read = elsa_now() - t0;
    *out = d;
    return ELSA_OK;
}

int elsa_stats_data_read_rows(elsa_context *ctx, const elsa_stats_data *d, int64_t i0,
                              int64_t count, double *out)
{
    if (i0 < 0 || count < 0 || i0 + count > d->n)
        return elsa_error(ctx, ELSA_EUSAGE, "rows %lld..%lld out of range (n = %lld)",
                          (long long)i0, (long long)(i0 + count - 1), (long long)d->n);
    if (full_pread(d->fd, out, sizeof(double) * (size_t)(count * d->E),
                   (off_t)(i0 * d->E) * (off_t)sizeof(double)))
        return elsa_error(ctx, ELSA_EIO, "cannot read the spill file: %s", strerror(errno));
    return ELSA_OK;
}

int elsa_stats_data_read_stripe(elsa_context *ctx, const elsa_stats_data *d, int32_t c0,
                                int32_t w, double *out)
{
    if (c0 < 0 || w < 1 || (int64_t)c0 + w > d->E)
        return elsa_error(ctx, ELSA_EUSAGE, "columns %d..%d out of range (E = %d)", c0,
                          c0 + w - 1, d->E);
    if (w == d->E) {
        int rc = elsa_stats_data_read_rows(ctx, d, 0, d->n, out);
        if (rc)
            return rc;
    } else {
        for (int64_t i = 0; i < d->n; i++)
            if (full_pread(d->fd, out + i * w, sizeof(double) * (size_t)w,
                           (off_t)(i * d->E + c0) * (off_t)sizeof(double)))
                return elsa_error(ctx, ELSA_EIO, "cannot read the spill file: %s",
                                  strerror(errno));
    }
    const double *m = d->mean + c0;
    for (int64_t i = 0; i < d->n; i++) {
        double *x = out + i * w;
        for (int32_t j = 0; j < w; j++)
            x[j] -= m[j];
    }
    return ELSA_OK;
}

int elsa_stats_data_gram(elsa_context *ctx, const elsa_stats_data *d, double *G, double *flops)
{
    const int64_t n = d->n;
    const int32_t w = d->stripe_cols;
    double *S = elsa_malloc(ctx, (size_t)(n * w), sizeof *S);
    if (!S)
        return ELSA_ENOMEM;
    memset(G, 0, sizeof(double) * (size_t)(n * n));
    int rc = ELSA_OK;
    for (int32_t c0 = 0; c0 < d->E && !rc; c0 += w) {
        int32_t wc = d->E - c0 < w ? d->E - c0 : w;
        rc = elsa_stats_data_read_stripe(ctx, d, c0, wc, S);
        if (!rc)
            cblas_dsyrk(CblasRowMajor, CblasLower, CblasNoTrans, (int)n, wc, 1.0, S, wc, 1.0, G,
                        (int)n);
    }
    elsa_free(S);
    if (rc)
        return rc;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++)
            G[i * n + j] = G[j * n + i];
    if (flops)
        *flops = (double)n * (double)(n + 1) * (double)d->E;
    return ELSA_OK;
}
