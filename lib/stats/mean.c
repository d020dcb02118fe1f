/* elsa stats: means of lengths and (circular) bending angles. */
#include "stats/mean.h"

#include <cblas.h>
#include <math.h>
#include <string.h>

#include "interp/combine.h"
#include "stats/stats_internal.h"

/* Row u unwrapped to ref in place (0 where ref is NaN: a boundary edge). */
static void unwrap_row(int32_t w, const double *ref, double *u)
{
    for (int32_t e = 0; e < w; e++)
        u[e] = isnan(ref[e]) ? 0 : elsa_interp_unwrap(u[e], ref[e]);
}

/* B = U^T W and the column sums of U over column stripes read straight from
 * the store, verified on the way (one dgemm per stripe with the n rows as
 * inner dimension: accumulating B over blocks of a few rows instead streams
 * the E x k matrix B through memory once per block).  The sums go row after
 * row, as the row pass sums: the same mean bit for bit. */
typedef struct bending_stripes {
    elsa_store_stripes *st;
    int64_t n;
    const double *ref, *W;
    int32_t k;
    double *sum, *B;
} bending_stripes;

static int bending_fill(elsa_context *ctx, void *arg, int part, int64_t i0, int64_t count,
                        int32_t c0, int32_t wc, double *U)
{
    (void)part;
    const bending_stripes *b = arg;
    int rc = elsa_store_stripes_read_verified(ctx, b->st, i0, count, c0, wc, U);
    for (int64_t i = 0; i < count && !rc; i++)
        unwrap_row(wc, b->ref + c0, U + i * wc);
    return rc;
}

static void bending_columns(void *arg, int32_t c0, int32_t wc, int32_t j0, int32_t cnt,
                            double *U)
{
    const bending_stripes *b = arg;
    for (int64_t i = 0; i < b->n; i++)
        for (int32_t e = j0; e < j0 + cnt; e++)
            b->sum[c0 + e] += U[i * wc + e];
}

static void bending_use(void *arg, int part, int32_t c0, int32_t wc, const double *U)
{
    const bending_stripes *b = arg;
    const int32_t h = wc / 2, j0 = part ? h : 0, cnt = part ? wc - h : h;
    if (cnt > 0)
        cblas_dgemm(CblasRowMajor, CblasTrans, CblasNoTrans, cnt, b->k, (int)b->n, 1.0, U + j0,
                    wc, b->W, b->k, 0.0, b->B + (int64_t)(c0 + j0) * b->k, b->k);
}

/* B (and with sum the column sums of the unwrapped angles) over the
 * stripes of the reader st. */
static int bending_by_stripes(elsa_context *ctx, elsa_store_stripes *st, int64_t n, int32_t E,
                              const double *ref, const double *W, int32_t k, int64_t stripe_bytes,
                              double *sum, double *B)
{
    bending_stripes b = {st, n, ref, W, k, sum, B};
    stats_stripe_job job = {n,           E,   stats_stripe_width(stripe_bytes, n, E),
                            bending_fill, sum ? bending_columns : NULL, bending_use, &b, NULL};
    return stats_stripe_pass(ctx, &job);
}

int stats_bending_pass(elsa_context *ctx, const elsa_store *s, const int64_t *rows, int64_t n,
                       const double *W, int32_t k, int64_t stripe_bytes, double *mean, double *B)
{
    const int32_t E = elsa_store_E(s);
    int64_t b = ((int64_t)4 << 20) / (8 * (int64_t)E);
    if (b < 1)
        b = 1;
    if (b > n)
        b = n;
    double *U = NULL;
    double *ref = elsa_malloc(ctx, (size_t)E, sizeof *ref);
    double *wsum = W ? elsa_malloc(ctx, (size_t)k, sizeof *wsum) : NULL;
    int rc = ref && (!W || wsum) ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        rc = elsa_store_row(ctx, s, ELSA_STORE_BENDING, rows[0], ref);
    /* B from stripes straight from the file where the angles are plain bytes;
     * the mean there too when the stripes verify the checksums (one row per
     * chunk), else from the rows through HDF5 (which verifies), and B there
     * as well, block by block, for a deflated store */
    elsa_store_stripes *st = NULL;
    if (!rc && W && elsa_store_stripes_plain(s, ELSA_STORE_BENDING))
        rc = elsa_store_stripes_alloc(ctx, s, ELSA_STORE_BENDING, rows, n, &st);
    const int by_stripes = st && elsa_store_stripes_verifies(st);
    if (!rc) {
        memset(mean, 0, sizeof(double) * (size_t)E);
        if (W)
            memset(B, 0, sizeof(double) * (size_t)E * (size_t)k);
    }
    if (!rc && !by_stripes && !(U = elsa_malloc(ctx, (size_t)(b * E), sizeof *U)))
        rc = ELSA_ENOMEM;
    for (int64_t i = 0; i < n && !rc && !by_stripes;) {
        int64_t cnt = 1;
        while (i + cnt < n && cnt < b && rows[i + cnt] == rows[i] + cnt)
            cnt++;
        rc = elsa_store_rows(ctx, s, ELSA_STORE_BENDING, rows[i], cnt, U);
        if (rc)
            break;
        for (int64_t r = 0; r < cnt; r++) {
            double *u = U + r * E;
            unwrap_row(E, ref, u);
            for (int32_t e = 0; e < E; e++)
                mean[e] += u[e];
        }
        if (W && !st)
            cblas_dgemm(CblasRowMajor, CblasTrans, CblasNoTrans, E, k, (int)cnt, 1.0, U, E,
                        W + i * k, k, 1.0, B, k);
        i += cnt;
    }
    elsa_free(U);
    if (!rc && st)
        rc = bending_by_stripes(ctx, st, n, E, ref, W, k, stripe_bytes,
                                by_stripes ? mean : NULL, B);
    elsa_store_stripes_free(&st);
    if (!rc) {
        for (int32_t e = 0; e < E; e++)
            mean[e] /= (double)n;
        if (W) {
            /* B = sum_i (u_i - mean) w_i^T = sum_i u_i w_i^T - mean (sum_i w_i)^T */
            for (int32_t j = 0; j < k; j++) {
                wsum[j] = 0;
                for (int64_t i = 0; i < n; i++)
                    wsum[j] += W[i * k + j];
            }
            for (int32_t e = 0; e < E; e++)
                for (int32_t j = 0; j < k; j++)
                    B[(int64_t)e * k + j] = isnan(ref[e]) ? 0 : B[(int64_t)e * k + j] -
                                                                   mean[e] * wsum[j];
        }
        for (int32_t e = 0; e < E; e++) { /* into (-pi, pi], DESIGN.md section 1 */
            double a = elsa_interp_unwrap(mean[e], 0.0);
            mean[e] = isnan(ref[e]) ? NAN : a <= -M_PI ? a + 2 * M_PI : a;
        }
    }
    elsa_free(ref);
    elsa_free(wsum);
    return rc;
}

void elsa_stats_mean_free(elsa_stats_mean **m)
{
    if (!m || !*m)
        return;
    elsa_free((*m)->lengths);
    elsa_free((*m)->bending);
    elsa_free(*m);
    *m = NULL;
}

int elsa_stats_mean_run(elsa_context *ctx, const elsa_store *s, const elsa_stats_selection *sel,
                        const elsa_stats_data_options *opts, elsa_stats_mean **out)
{
    const double t0 = elsa_now();
    elsa_stats_data *d = NULL;
    int rc = elsa_stats_data_load(ctx, s, sel, opts, &d);
    if (rc)
        return rc;
    const int32_t E = elsa_store_E(s);
    const int64_t n = sel->n;
    elsa_stats_mean *m = elsa_malloc(ctx, 1, sizeof *m);
    double *row = elsa_malloc(ctx, (size_t)E, sizeof *row);
    rc = m && row ? ELSA_OK : ELSA_ENOMEM;
    if (!rc) {
        m->n = n;
        m->E = E;
        m->lengths = elsa_malloc(ctx, (size_t)E, sizeof *m->lengths);
        m->bending = elsa_malloc(ctx, (size_t)E, sizeof *m->bending);
        rc = m->lengths && m->bending ? ELSA_OK : ELSA_ENOMEM;
    }
    if (!rc) {
        const double *mu = elsa_stats_data_mean(d);
        /* the row nearest the mean (in the scaled space) */
        m->nearest_row = sel->rows[0];
        m->nearest_distance = INFINITY;
        for (int64_t i = 0; i < n && !rc; i++) {
            rc = elsa_stats_data_read_rows(ctx, d, i, 1, row);
            double d2 = 0;
            for (int32_t e = 0; e < E && !rc; e++)
                d2 += (row[e] - mu[e]) * (row[e] - mu[e]);
            if (!rc && d2 < m->nearest_distance) {
                m->nearest_distance = d2;
                m->nearest_row = sel->rows[i];
            }
        }
        m->nearest_distance = sqrt(m->nearest_distance);
        double size = 0;
        const double *sc = elsa_stats_data_scale(d);
        for (int64_t i = 0; i < n; i++)
            size += sc[i] / (double)n;
        for (int32_t e = 0; e < E; e++)
            m->lengths[e] = mu[e] * size;
    }
    if (!rc)
        rc = stats_bending_pass(ctx, s, sel->rows, n, NULL, 0, 0, m->bending, NULL);
    elsa_free(row);
    elsa_stats_data_free(&d);
    if (rc) {
        elsa_stats_mean_free(&m);
        return rc;
    }
    m->seconds = elsa_now() - t0;
    *out = m;
    return ELSA_OK;
}
