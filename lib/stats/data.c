/* elsa stats: the selected rows, read once (spilled for deflated stores), and their
 * centred Gram matrix. */
#include "stats/data.h"

#include "core/file.h"
#include "stats/stats_internal.h"

#include <cblas.h>
#include <errno.h>
#include <float.h>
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
    int fd;                /* the spill: n x E doubles, row-major; unlinked (-1: direct) */
    elsa_store_stripes *direct; /* or the rows read straight from the store file */
    int32_t stripe_cols;
    double *gram;          /* n x n when formed at load (opts.gram), else NULL */
    double seconds_read, seconds_gram;
    int single_pass;       /* the load read the store once, the Gram formed on the way */
};

elsa_stats_data_options elsa_stats_data_options_default(void)
{
    elsa_stats_data_options o;
    memset(&o, 0, sizeof o);
    o.block_bytes = (int64_t)4 << 20;
    o.stripe_bytes = 0; /* 8 MiB here; PCA sizes them by its modes */
    o.direct = 1;
    return o;
}

void elsa_stats_data_free(elsa_stats_data **d)
{
    if (!d || !*d)
        return;
    if ((*d)->fd >= 0)
        close((*d)->fd);
    elsa_store_stripes_free(&(*d)->direct);
    elsa_free((*d)->rows);
    elsa_free((*d)->mean);
    elsa_free((*d)->scale);
    elsa_free((*d)->gram);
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
double elsa_stats_data_seconds_gram(const elsa_stats_data *d) { return d->seconds_gram; }
int elsa_stats_data_direct(const elsa_stats_data *d) { return d->direct != NULL; }
int elsa_stats_data_single_pass(const elsa_stats_data *d) { return d->single_pass; }

int32_t stats_stripe_width(int64_t stripe_bytes, int64_t n, int32_t E)
{
    int64_t w = (stripe_bytes > 0 ? stripe_bytes : (int64_t)8 << 20) / (8 * n);
    return (int32_t)(w < 256 ? (256 < E ? 256 : E) : w > E ? E : w);
}

static int spill_error(elsa_context *ctx, const char *what)
{
    return elsa_error(ctx, ELSA_EIO, "cannot %s the spill file: %s", what,
                      errno ? strerror(errno) : "end of file");
}

/* A new data object, with its spill file open (unlinked at once) when spill. */
static int data_begin(elsa_context *ctx, int64_t n, int32_t E,
                      const elsa_stats_data_options *opts, int spill, elsa_stats_data **out)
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
    d->stripe_cols = stats_stripe_width(opts->stripe_bytes, n, E);
    if (!spill) {
        *out = d;
        return ELSA_OK;
    }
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

/* The first length of rows i0..i0+count-1 of a stripe (columns c0.., w
 * wide; X points at row i0) that is not positive and finite, raised as
 * data_put raises it; ELSA_OK when there is none. */
static int stripe_check(elsa_context *ctx, const elsa_stats_data *d, const double *X, int64_t i0,
                        int64_t count, int32_t c0, int32_t w, const char *where)
{
    int bad = 0; /* without a branch per element (it vectorises), the culprit after */
    for (int64_t q = 0; q < count * w; q++)
        bad |= !(X[q] > 0 && X[q] <= DBL_MAX);
    for (int64_t q = 0; bad && q < count * w; q++)
        if (!(X[q] > 0 && X[q] <= DBL_MAX))
            return elsa_error(ctx, ELSA_EINPUT, "%srow %lld: edge %lld has length %g (not "
                              "positive and finite)", where, (long long)d->rows[i0 + q / w],
                              (long long)(c0 + q % w), X[q]);
    return ELSA_OK;
}

/* Scales, checks and sums a block of rows, then appends it to the spill (if
 * any). */
static int data_put(elsa_context *ctx, elsa_stats_data *d, int64_t i0, int64_t count,
                    double *X, double *sum, const char *where)
{
    const int32_t E = d->E;
    for (int64_t r = 0; r < count; r++) {
        double *x = X + r * E, total = 0;
        int rc = stripe_check(ctx, d, x, i0 + r, 1, 0, E, where);
        if (rc)
            return rc;
        if (d->scale_normalise) {
            for (int32_t e = 0; e < E; e++)
                total += x[e];
            for (int32_t e = 0; e < E; e++)
                x[e] /= total;
        }
        d->scale[i0 + r] = d->scale_normalise ? total : 1.0;
        for (int32_t e = 0; e < E; e++)
            sum[e] += x[e];
    }
    if (d->fd >= 0 && elsa_file_pwrite_full(d->fd, X, sizeof(double) * (size_t)(count * E),
                                            i0 * E * (int64_t)sizeof(double)))
        return spill_error(ctx, "write");
    return ELSA_OK;
}

/* m[j0..j0+cnt-1] := the mean of those columns of a stripe (all n rows),
 * summed row after row as data_put sums: the same mean bit for bit. */
static void stripe_mean(int64_t n, int32_t wc, int32_t j0, int32_t cnt, const double *S,
                        double *m)
{
    for (int32_t j = j0; j < j0 + cnt; j++)
        m[j] = 0;
    for (int64_t i = 0; i < n; i++)
        for (int32_t j = j0; j < j0 + cnt; j++)
            m[j] += S[i * wc + j];
    for (int32_t j = j0; j < j0 + cnt; j++)
        m[j] /= (double)n;
}

void stats_stripe_centre(int64_t n, int32_t wc, int32_t j0, int32_t cnt, const double *m,
                         double *S)
{
    for (int64_t i = 0; i < n; i++)
        for (int32_t j = j0; j < j0 + cnt; j++)
            S[i * wc + j] -= m[j];
}

/* The Gram matrix over stripes: read (and, in the single pass, verified,
 * checked and summed for the mean), centred, added; both triangles at the
 * end.  One code for both passes: the same sums in the same order. */
typedef struct gram_pass {
    const elsa_stats_data *d;
    double *mean;      /* the single pass: the mean it forms (d->mean); else NULL */
    const char *where; /* the single pass: the store, for messages */
    double *G;
} gram_pass;

static int gram_fill(elsa_context *ctx, void *arg, int64_t i0, int64_t count, int32_t c0,
                     int32_t wc, double *X)
{
    const gram_pass *g = arg;
    if (!g->mean)
        return elsa_stats_data_read_block(ctx, g->d, i0, count, c0, wc, X);
    int rc = elsa_store_stripes_read_verified(ctx, g->d->direct, i0, count, c0, wc, X);
    return rc ? rc : stripe_check(ctx, g->d, X, i0, count, c0, wc, g->where);
}

static void gram_columns(void *arg, int32_t c0, int32_t wc, int32_t j0, int32_t cnt, double *S)
{
    const gram_pass *g = arg;
    if (g->mean)
        stripe_mean(g->d->n, wc, j0, cnt, S, g->mean + c0);
    stats_stripe_centre(g->d->n, wc, j0, cnt, (g->mean ? g->mean : g->d->mean) + c0, S);
}

static void gram_use(void *arg, int part, int32_t c0, int32_t wc, const double *S)
{
    (void)c0;
    const gram_pass *g = arg;
    stats_gram_part(part, g->d->n, wc, S, g->G);
}

static int gram_run(elsa_context *ctx, const elsa_stats_data *d, double *mean, const char *where,
                    double *G)
{
    const int64_t n = d->n;
    memset(G, 0, sizeof(double) * (size_t)(n * n));
    gram_pass g = {d, mean, where, G};
    stats_stripe_job job = {n, d->E, d->stripe_cols, gram_fill, gram_columns, gram_use, &g};
    int rc = stats_stripe_pass(ctx, &job);
    for (int64_t i = 0; i < n && !rc; i++)
        for (int64_t j = i + 1; j < n; j++)
            G[i * n + j] = G[j * n + i];
    return rc;
}

/* The single pass over stripes that verify their checksums. */
static int data_fused(elsa_context *ctx, elsa_stats_data *d, const char *where)
{
    const int64_t n = d->n;
    d->gram = elsa_malloc(ctx, (size_t)(n * n), sizeof *d->gram);
    if (!d->gram)
        return ELSA_ENOMEM;
    for (int64_t i = 0; i < n; i++)
        d->scale[i] = 1.0;
    const double t = elsa_now();
    int rc = gram_run(ctx, d, d->mean, where, d->gram);
    d->seconds_gram = elsa_now() - t;
    return rc;
}

static int data_keep_gram(elsa_context *ctx, elsa_stats_data *d);

int elsa_stats_data_load(elsa_context *ctx, const elsa_store *s, const elsa_stats_selection *sel,
                         const elsa_stats_data_options *opts, elsa_stats_data **out)
{
    elsa_stats_data_options dflt = elsa_stats_data_options_default();
    if (!opts)
        opts = &dflt;
    const double t0 = elsa_now();
    const int32_t E = elsa_store_E(s);
    elsa_store_stripes *direct = NULL;
    /* a deflated store's rows are not plain bytes: the spill it is */
    if (opts->direct && sel->n > 0 && elsa_store_stripes_plain(s, ELSA_STORE_LENGTHS)) {
        int st = elsa_store_stripes_alloc(ctx, s, ELSA_STORE_LENGTHS, sel->rows, sel->n, &direct);
        if (st)
            return st;
    }
    elsa_stats_data *d = NULL;
    int rc = data_begin(ctx, sel->n, E, opts, !direct, &d);
    if (rc) {
        elsa_store_stripes_free(&direct);
        return rc;
    }
    d->direct = direct;
    memcpy(d->rows, sel->rows, sizeof(int64_t) * (size_t)sel->n);
    char where[300];
    snprintf(where, sizeof where, "%s: ", elsa_store_path(s));
    if (direct && opts->gram && !opts->scale_normalise && elsa_store_stripes_verifies(direct)) {
        rc = data_fused(ctx, d, where);
        d->single_pass = 1;
        d->seconds_read = elsa_now() - t0 - d->seconds_gram;
        if (rc)
            elsa_stats_data_free(&d);
        *out = d;
        return rc;
    }
    int64_t bb = opts->block_bytes > 0 ? opts->block_bytes : (int64_t)4 << 20;
    int64_t b = bb / (8 * (int64_t)E);
    if (b < 1)
        b = 1;
    if (b > sel->n)
        b = sel->n;
    double *X = elsa_malloc(ctx, (size_t)(b * E), sizeof *X);
    double *sum = elsa_malloc(ctx, (size_t)E, sizeof *sum);
    rc = X && sum ? ELSA_OK : ELSA_ENOMEM;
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
    d->seconds_read = elsa_now() - t0;
    if (!rc && opts->gram)
        rc = data_keep_gram(ctx, d);
    if (rc) {
        elsa_stats_data_free(&d);
        return rc;
    }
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
    int rc = data_begin(ctx, n, E, opts, 1, &d);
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

/* Rows i0.. x columns c0.. straight from the store, scaled as data_put scales
 * them on the way to the spill (the same division: identical values). */
static int block_direct(elsa_context *ctx, const elsa_stats_data *d, int64_t i0, int64_t count,
                        int32_t c0, int32_t w, double *out)
{
    int rc = elsa_store_stripes_read(ctx, d->direct, i0, count, c0, w, out);
    if (rc || !d->scale_normalise)
        return rc;
    for (int64_t i = 0; i < count; i++) {
        double *x = out + i * w, total = d->scale[i0 + i];
        for (int32_t j = 0; j < w; j++)
            x[j] /= total;
    }
    return ELSA_OK;
}

int elsa_stats_data_read_rows(elsa_context *ctx, const elsa_stats_data *d, int64_t i0,
                              int64_t count, double *out)
{
    if (i0 < 0 || count < 0 || i0 + count > d->n)
        return elsa_error(ctx, ELSA_EUSAGE, "rows %lld..%lld out of range (n = %lld)",
                          (long long)i0, (long long)(i0 + count - 1), (long long)d->n);
    if (d->direct)
        return block_direct(ctx, d, i0, count, 0, d->E, out);
    if (elsa_file_pread_full(d->fd, out, sizeof(double) * (size_t)(count * d->E),
                             i0 * d->E * (int64_t)sizeof(double)))
        return spill_error(ctx, "read");
    return ELSA_OK;
}

int elsa_stats_data_read_block(elsa_context *ctx, const elsa_stats_data *d, int64_t i0,
                               int64_t count, int32_t c0, int32_t w, double *out)
{
    if (i0 < 0 || count < 0 || i0 + count > d->n || c0 < 0 || w < 1 || (int64_t)c0 + w > d->E)
        return elsa_error(ctx, ELSA_EUSAGE, "rows %lld+%lld, columns %d+%d out of range "
                          "(%lld x %d)", (long long)i0, (long long)count, c0, w,
                          (long long)d->n, d->E);
    if (d->direct)
        return block_direct(ctx, d, i0, count, c0, w, out);
    if (w == d->E)
        return elsa_stats_data_read_rows(ctx, d, i0, count, out);
    for (int64_t i = 0; i < count; i++)
        if (elsa_file_pread_full(d->fd, out + i * w, sizeof(double) * (size_t)w,
                                 ((i0 + i) * d->E + c0) * (int64_t)sizeof(double)))
            return spill_error(ctx, "read");
    return ELSA_OK;
}

int elsa_stats_data_read_stripe(elsa_context *ctx, const elsa_stats_data *d, int32_t c0,
                                int32_t w, double *out)
{
    int rc = elsa_stats_data_read_block(ctx, d, 0, d->n, c0, w, out);
    if (!rc)
        stats_stripe_centre(d->n, w, 0, w, d->mean + c0, out);
    return rc;
}

int elsa_stats_data_gram(elsa_context *ctx, const elsa_stats_data *d, double *G, double *flops)
{
    const int64_t n = d->n;
    if (flops)
        *flops = (double)n * (double)(n + 1) * (double)d->E;
    if (d->gram) {
        memcpy(G, d->gram, sizeof(double) * (size_t)(n * n));
        return ELSA_OK;
    }
    return gram_run(ctx, d, NULL, NULL, G);
}

/* opts.gram after the first pass: the Gram matrix over the stripes, kept. */
static int data_keep_gram(elsa_context *ctx, elsa_stats_data *d)
{
    double *G = elsa_malloc(ctx, (size_t)(d->n * d->n), sizeof *G);
    if (!G)
        return ELSA_ENOMEM;
    const double t = elsa_now();
    int rc = elsa_stats_data_gram(ctx, d, G, NULL);
    d->seconds_gram = elsa_now() - t;
    if (rc)
        elsa_free(G);
    else
        d->gram = G;
    return rc;
}
