/* elsa stats: the examples of a statistical shape for the embedder. */
#include "stats/examples.h"

#include <math.h>
#include <string.h>

#include "mesh/intersect.h"

void elsa_stats_examples_free(elsa_stats_examples **x)
{
    if (!x || !*x)
        return;
    elsa_stats_examples *p = *x;
    elsa_free(p->rows);
    elsa_embed_bending_range_free(&p->range);
    elsa_free(p->length_min);
    elsa_free(p->length_max);
    elsa_free(p->near);
    elsa_free(p->near_distance);
    elsa_free(p->near_beta);
    elsa_free(p->near_X);
    elsa_free(p->near_name);
    elsa_free(p->starts);
    elsa_free(p);
    *x = NULL;
}

static int examples_buffers(elsa_context *ctx, elsa_stats_examples *x)
{
    const size_t E = (size_t)x->E, k = (size_t)x->k;
    x->rows = elsa_malloc(ctx, (size_t)x->n, sizeof(int64_t));
    x->length_min = elsa_malloc(ctx, E, sizeof(double));
    x->length_max = elsa_malloc(ctx, E, sizeof(double));
    x->near = elsa_malloc(ctx, k, sizeof(int64_t));
    x->near_distance = elsa_malloc(ctx, k, sizeof(double));
    x->near_beta = elsa_malloc(ctx, k * E, sizeof(double));
    x->near_X = elsa_malloc(ctx, k * 3 * (size_t)x->V, sizeof(double));
    x->near_name = elsa_malloc(ctx, k, ELSA_STORE_STRING_MAX);
    x->starts = elsa_malloc(ctx, k, sizeof(elsa_embed_start));
    if (!x->rows || !x->length_min || !x->length_max || !x->near || !x->near_distance ||
        !x->near_beta || !x->near_X || !x->near_name || !x->starts)
        return ELSA_ENOMEM;
    return elsa_embed_bending_range_alloc(ctx, x->E, &x->range);
}

/* One pass: the bending range, the length range and (when asked) the most
 * self-intersecting pairs of any row. */
static int examples_pass(elsa_context *ctx, const elsa_store *s, elsa_stats_examples *x,
                         int intersections)
{
    const elsa_topology *t = elsa_store_topology(s);
    double *row = elsa_malloc(ctx, (size_t)(x->E > 3 * x->V ? x->E : 3 * x->V), sizeof(double));
    elsa_intersector *it = NULL;
    int rc = row ? ELSA_OK : ELSA_ENOMEM;
    if (!rc && intersections)
        rc = elsa_intersector_alloc(ctx, t, &it);
    x->intersections = intersections ? 0 : -1;
    for (int32_t e = 0; e < x->E; e++) {
        x->length_min[e] = INFINITY;
        x->length_max[e] = 0;
    }
    for (int64_t i = 0; !rc && i < x->n; i++) {
        rc = elsa_store_row(ctx, s, ELSA_STORE_BENDING, x->rows[i], row);
        if (rc)
            break;
        elsa_embed_bending_range_add(x->range, row);
        rc = elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, x->rows[i], row);
        for (int32_t e = 0; !rc && e < x->E; e++) {
            x->length_min[e] = fmin(x->length_min[e], row[e]);
            x->length_max[e] = fmax(x->length_max[e], row[e]);
        }
        if (!rc && it)
            rc = elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, x->rows[i], row);
        elsa_intersect_report ir;
        if (!rc && it && !(rc = elsa_intersector_self_intersections(ctx, it, row, NULL, &ir)) &&
            ir.pairs > x->intersections)
            x->intersections = ir.pairs;
    }
    elsa_intersector_free(&it);
    elsa_free(row);
    return rc;
}

int elsa_stats_examples_alloc(elsa_context *ctx, const elsa_store *s,
                              const elsa_stats_selection *sel, int32_t k, int intersections,
                              elsa_stats_examples **out)
{
    if (k < 0 || !sel || sel->n < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "examples: %s",
                          k < 0 ? "negative number of starts" : "an empty selection");
    elsa_stats_examples *x = elsa_malloc(ctx, 1, sizeof *x);
    if (!x)
        return ELSA_ENOMEM;
    x->E = elsa_store_E(s);
    x->V = elsa_store_V(s);
    x->n = sel->n;
    x->k = k ? k : ELSA_STATS_EXAMPLE_STARTS;
    if (x->k > x->n)
        x->k = (int32_t)x->n;
    int rc = examples_buffers(ctx, x);
    if (!rc) {
        memcpy(x->rows, sel->rows, sizeof(int64_t) * (size_t)x->n);
        rc = examples_pass(ctx, s, x, intersections);
    }
    if (rc) {
        elsa_stats_examples_free(&x);
        return rc;
    }
    *out = x;
    return ELSA_OK;
}

/* The k rows nearest L in x->near (nearest first), by one pass over the
 * rows' lengths. */
static int nearest_rows(elsa_context *ctx, elsa_stats_examples *x, const elsa_store *s,
                        const double *L)
{
    double *row = elsa_malloc(ctx, (size_t)x->E, sizeof(double));
    if (!row)
        return ELSA_ENOMEM;
    int rc = ELSA_OK;
    int32_t have = 0;
    for (int64_t i = 0; i < x->n && !rc; i++) {
        rc = elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, x->rows[i], row);
        double d = 0;
        for (int32_t e = 0; !rc && e < x->E; e++)
            d += (row[e] - L[e]) * (row[e] - L[e]);
        d = sqrt(d);
        int32_t j = have < x->k ? have++ : x->k;
        while (j > 0 && !(x->near_distance[j - 1] <= d)) { /* insert, nearest first */
            if (j < x->k) {
                x->near[j] = x->near[j - 1];
                x->near_distance[j] = x->near_distance[j - 1];
            }
            j--;
        }
        if (j < x->k) {
            x->near[j] = x->rows[i];
            x->near_distance[j] = d;
        }
    }
    elsa_free(row);
    return rc;
}

int elsa_stats_examples_target(elsa_context *ctx, elsa_stats_examples *x, const elsa_store *s,
                               const double *L, const double *beta, const double *Xref,
                               elsa_embed_target *T)
{
    int rc = nearest_rows(ctx, x, s, L);
    for (int32_t j = 0; !rc && j < x->k; j++) {
        double *b = x->near_beta + (size_t)j * (size_t)x->E;
        double *X = x->near_X + (size_t)j * 3 * (size_t)x->V;
        char *name = x->near_name + (size_t)j * ELSA_STORE_STRING_MAX;
        rc = elsa_store_row(ctx, s, ELSA_STORE_BENDING, x->near[j], b);
        if (!rc)
            rc = elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, x->near[j], X);
        if (!rc)
            rc = elsa_store_row_name(ctx, s, x->near[j], name, ELSA_STORE_STRING_MAX);
        x->starts[j].beta = b;
        x->starts[j].X = X;
        x->starts[j].name = name;
    }
    if (rc)
        return rc;
    memset(T, 0, sizeof *T);
    T->L = L;
    T->beta = beta;
    T->Xref = Xref;
    T->n_starts = x->k;
    T->starts = x->starts;
    T->range = x->range;
    T->example_intersections = x->intersections;
    return ELSA_OK;
}

int32_t elsa_stats_examples_floor(const elsa_stats_examples *x, double *L)
{
    int32_t raised = 0;
    for (int32_t e = 0; e < x->E; e++)
        if (!(L[e] > 0) && isfinite(x->length_min[e]) && x->length_min[e] > 0) {
            L[e] = x->length_min[e];
            raised++;
        }
    return raised;
}
