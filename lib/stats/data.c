/* elsa stats: the selected rows, read once (spilled for deflated stores), and their
 * centred Gram matrix. */
#include "stats/data.h"

#include "mesh/geometry.h"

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
    double *stripes;       /* n x stripe_cols, kept for the passes (stats_data_stripes) */
    double *shift;         /* E: subtracted from the rows before the Gram and modes products
                              (stats_data_shift) */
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
    elsa_free((*d)->stripes);
    elsa_free((*d)->shift);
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

double *stats_data_stripes(elsa_context *ctx, elsa_stats_data *d)
{
    if (!d->stripes)
        d->stripes = elsa_malloc_large(ctx, (size_t)(d->n * d->stripe_cols), sizeof *d->stripes);
    return d->stripes;
}

const double *stats_data_shift(const elsa_stats_data *d) { return d->shift; }

double *stats_data_take_gram(elsa_stats_data *d)
{
    double *G = d->gram;
    d->gram = NULL;
    return G;
}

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
    d->shift = elsa_malloc(ctx, (size_t)E, sizeof *d->shift);
    if (!d->rows || !d->mean || !d->scale || !d->shift) {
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
 * wide; X points at row i0) outside [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX], raised as
 * data_put raises it; ELSA_OK when there is none. */
static int stripe_check(elsa_context *ctx, const elsa_stats_data *d, const double *X, int64_t i0,
                        int64_t count, int32_t c0, int32_t w, const char *where)
{
    int bad = 0; /* without a branch per element (it vectorises), the culprit after */
    for (int64_t q = 0; q < count * w; q++)
        bad |= !elsa_length_ok(X[q]);
    for (int64_t q = 0; bad && q < count * w; q++)
        if (!elsa_length_ok(X[q]))
            return elsa_error(ctx, ELSA_EINPUT, "%srow %lld: edge %lld has length %g (outside "
                              "the lengths elsa takes, [%g, %g])", where,
                              (long long)d->rows[i0 + q / w], (long long)(c0 + q % w), X[q],
                              ELSA_LENGTH_MIN, ELSA_LENGTH_MAX);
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

int stats_data_read_shifted(elsa_context *ctx, const elsa_stats_data *d, int64_t i0,
                            int64_t count, int32_t c0, int32_t wc, double *X)
{
    const double *c = d->shift + c0;
    for (int64_t r = 0; r < count; r++) {
        double *x = X + r * wc; /* row by row: shifted while in cache */
        int rc = elsa_stats_data_read_block(ctx, d, i0 + r, 1, c0, wc, x);
        if (rc)
            return rc;
        for (int32_t j = 0; j < wc; j++)
            x[j] -= c[j];
    }
    return ELSA_OK;
}

/* The Gram matrix over stripes, both triangles.  The rows are shifted by
 * d->shift as they arrive (no pass of its own over the stripe), and the
 * Gram matrix of the shifted rows is double-centred at the end:
 * (I - 11^T/n) G (I - 11^T/n) is the Gram matrix of the centred rows, for
 * any shift.  The single pass shifts by the first row (the mean is not
 * known until the end; the rows' spread, not their size, then sets the
 * rounding), verifies, checks and sums each row for the mean; the other
 * passes shift by the mean itself. */
typedef struct gram_pass {
    const elsa_stats_data *d;
    double *sum[2];    /* the single pass: each worker's sums of shifted rows (E); else NULL */
    const char *where; /* the single pass: the store, for messages */
    double *G;
} gram_pass;

static int gram_fill(elsa_context *ctx, void *arg, int part, int64_t i0, int64_t count,
                     int32_t c0, int32_t wc, double *X)
{
    const gram_pass *g = arg;
    if (!g->sum[0])
        return stats_data_read_shifted(ctx, g->d, i0, count, c0, wc, X);
    const double *c = g->d->shift + c0;
    double *sum = g->sum[part] + c0;
    for (int64_t r = 0; r < count; r++) {
        double *x = X + r * wc;
        int rc = elsa_store_stripes_read_verified(ctx, g->d->direct, i0 + r, 1, c0, wc, x);
        if (!rc)
            rc = stripe_check(ctx, g->d, x, i0 + r, 1, c0, wc, g->where);
        if (rc)
            return rc;
        for (int32_t j = 0; j < wc; j++) {
            x[j] -= c[j];
            sum[j] += x[j];
        }
    }
    return ELSA_OK;
}

static void gram_use(void *arg, int part, int32_t c0, int32_t wc, const double *S)
{
    (void)c0;
    const gram_pass *g = arg;
    stats_gram_part(part, g->d->n, wc, S, g->G);
}

/* G := (I - 11^T/n) G (I - 11^T/n) for G symmetric, its lower triangle
 * given; both triangles on return, exactly symmetric. */
static int double_centre(elsa_context *ctx, int64_t n, double *G)
{
    double *a = elsa_malloc(ctx, (size_t)n, sizeof *a), c = 0;
    if (!a)
        return ELSA_ENOMEM;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++)
            G[i * n + j] = G[j * n + i];
    for (int64_t i = 0; i < n; i++) {
        double t = 0;
        for (int64_t j = 0; j < n; j++)
            t += G[i * n + j];
        a[i] = t / (double)n;
        c += a[i];
    }
    c /= (double)n;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = 0; j <= i; j++)
            G[i * n + j] = G[j * n + i] = G[i * n + j] - a[i] - a[j] + c;
    elsa_free(a);
    return ELSA_OK;
}

static int gram_run(elsa_context *ctx, const elsa_stats_data *d, double *sum[2],
                    const char *where, double *G, double *S)
{
    const int64_t n = d->n;
    memset(G, 0, sizeof(double) * (size_t)(n * n));
    gram_pass g = {d, {sum ? sum[0] : NULL, sum ? sum[1] : NULL}, where, G};
    stats_stripe_job job = {n, d->E, d->stripe_cols, gram_fill, NULL, gram_use, &g, S};
    int rc = stats_stripe_pass(ctx, &job);
    if (!rc)
        rc = double_centre(ctx, n, G);
    return rc;
}

/* The single pass over stripes that verify their checksums: the shift is
 * the first row (verified with the rest in the pass), the mean the shift
 * plus the mean of the shifted rows. */
static int data_fused(elsa_context *ctx, elsa_stats_data *d, const char *where)
{
    const int64_t n = d->n;
    const int32_t E = d->E;
    d->gram = elsa_malloc_large(ctx, (size_t)(n * n), sizeof *d->gram);
    double *S = stats_data_stripes(ctx, d);
    double *sum = elsa_malloc(ctx, 2 * (size_t)E, sizeof *sum);
    int rc = d->gram && S && sum ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        rc = elsa_store_stripes_read(ctx, d->direct, 0, 1, 0, E, d->shift);
    const double t = elsa_now();
    if (!rc) {
        for (int64_t i = 0; i < n; i++)
            d->scale[i] = 1.0;
        memset(sum, 0, sizeof *sum * 2 * (size_t)E);
        double *sums[2] = {sum, sum + E};
        rc = gram_run(ctx, d, sums, where, d->gram, S);
    }
    for (int32_t e = 0; e < E && !rc; e++)
        d->mean[e] = d->shift[e] + (sum[e] + sum[E + e]) / (double)n;
    d->seconds_gram = elsa_now() - t;
    elsa_free(sum);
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
            d->shift[e] = d->mean[e] = sum[e] / (double)d->n;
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
            d->shift[e] = d->mean[e] = sum[e] / (double)n;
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
    for (int64_t i = 0; i < d->n && !rc; i++)
        for (int32_t j = 0; j < w; j++)
            out[i * w + j] -= d->mean[c0 + j];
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
    return gram_run(ctx, d, NULL, NULL, G, NULL);
}

/* opts.gram after the first pass: the Gram matrix over the stripes, kept. */
static int data_keep_gram(elsa_context *ctx, elsa_stats_data *d)
{
    double *G = elsa_malloc(ctx, (size_t)(d->n * d->n), sizeof *G);
    if (!G)
        return ELSA_ENOMEM;
    double *S = stats_data_stripes(ctx, d);
    const double t = elsa_now();
    int rc = S ? gram_run(ctx, d, NULL, NULL, G, S) : ELSA_ENOMEM;
    d->seconds_gram = elsa_now() - t;
    if (rc)
        elsa_free(G);
    else
        d->gram = G;
    return rc;
}
