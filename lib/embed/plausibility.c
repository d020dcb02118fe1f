/* elsa embed: the inputs' bending range and the `outside` measure. */
#include "embed/plausibility.h"

#include <math.h>

int elsa_embed_bending_range_alloc(elsa_context *ctx, int32_t E, elsa_embed_bending_range **out)
{
    if (E < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "bending range: %d edges (at least 1)", E);
    elsa_embed_bending_range *r = elsa_malloc(ctx, 1, sizeof *r);
    if (!r)
        return ELSA_ENOMEM;
    r->E = E;
    r->ref = elsa_malloc(ctx, (size_t)E, sizeof(double));
    r->lo = elsa_malloc(ctx, (size_t)E, sizeof(double));
    r->hi = elsa_malloc(ctx, (size_t)E, sizeof(double));
    if (!r->ref || !r->lo || !r->hi) {
        elsa_embed_bending_range_free(&r);
        return ELSA_ENOMEM;
    }
    *out = r;
    return ELSA_OK;
}

void elsa_embed_bending_range_free(elsa_embed_bending_range **r)
{
    if (!r || !*r)
        return;
    elsa_free((*r)->ref);
    elsa_free((*r)->lo);
    elsa_free((*r)->hi);
    elsa_free(*r);
    *r = NULL;
}

void elsa_embed_bending_range_add(elsa_embed_bending_range *r, const double *beta)
{
    if (r->n == 0)
        for (int32_t e = 0; e < r->E; e++) {
            r->ref[e] = beta[e];
            r->lo[e] = r->hi[e] = 0;
        }
    else
        for (int32_t e = 0; e < r->E; e++) {
            if (!isfinite(r->ref[e]))
                continue;
            double d = remainder(beta[e] - r->ref[e], 2 * M_PI);
            if (d < r->lo[e])
                r->lo[e] = d;
            if (d > r->hi[e])
                r->hi[e] = d;
        }
    r->n++;
}

double elsa_embed_bending_range_outside(const elsa_embed_bending_range *r, const double *beta,
                                        double margin, int32_t *outside_edges, uint8_t *flags)
{
    int32_t interior = 0, out = 0;
    for (int32_t e = 0; e < r->E; e++) {
        int o = 0;
        if (r->n > 0 && isfinite(r->ref[e])) {
            interior++;
            double d = remainder(beta[e] - r->ref[e], 2 * M_PI);
            o = !(d >= r->lo[e] - margin && d <= r->hi[e] + margin);
            out += o;
        }
        if (flags)
            flags[e] = (uint8_t)o;
    }
    if (outside_edges)
        *outside_edges = out;
    return interior ? (double)out / interior : 0.0;
}
