/* elsa embed: local repair of a stalled dihedral solve. */
#include "embed/repair.h"

#include <math.h>
#include <string.h>

#include "embed/closure.h"
#include "mesh/geometry.h"

elsa_embed_repair_options elsa_embed_repair_options_default(void)
{
    elsa_embed_repair_options o = {1e-4, 3, 20};
    return o;
}

/* mark := mark grown by one ring (through the edges); grown is scratch. */
static void grow(const elsa_topology *t, uint8_t *mark, uint8_t *grown)
{
    memcpy(grown, mark, (size_t)t->V);
    for (int32_t e = 0; e < t->E; e++) {
        int32_t a = t->edges[2 * e], b = t->edges[2 * e + 1];
        if (mark[a] || mark[b])
            grown[a] = grown[b] = 1;
    }
    memcpy(mark, grown, (size_t)t->V);
}

/* One sweep: every marked vertex of Y half-way to its neighbours' mean
 * (Jacobi: the sums from the sweep's start, in acc). */
static void smooth(const elsa_topology *t, const uint8_t *mark, double *Y, double *acc)
{
    memset(acc, 0, sizeof(double) * 3 * (size_t)t->V);
    for (int32_t e = 0; e < t->E; e++) {
        int32_t a = t->edges[2 * e], b = t->edges[2 * e + 1];
        for (int k = 0; k < 3; k++) {
            acc[3 * a + k] += Y[3 * b + k];
            acc[3 * b + k] += Y[3 * a + k];
        }
    }
    for (int32_t v = 0; v < t->V; v++) {
        const int32_t deg = elsa_topology_degree(t, v);
        if (mark[v] && deg > 0)
            for (int k = 0; k < 3; k++)
                Y[3 * v + k] = 0.5 * Y[3 * v + k] + 0.5 * acc[3 * v + k] / deg;
    }
}

int elsa_embed_repair_guess(elsa_context *ctx, const elsa_topology *t, const double *theta,
                            const double *beta, const double *X,
                            const elsa_embed_repair_options *opts, double *guess, int32_t *patch)
{
    elsa_embed_repair_options o = opts ? *opts : elsa_embed_repair_options_default();
    const int32_t V = t->V, E = t->E;
    double *pv = elsa_malloc(ctx, (size_t)V, sizeof *pv);
    double *Y = elsa_malloc(ctx, 3 * (size_t)V, sizeof *Y);
    double *acc = elsa_malloc(ctx, 3 * (size_t)V, sizeof *acc);
    uint8_t *mark = elsa_malloc(ctx, (size_t)V, 1), *grown = elsa_malloc(ctx, (size_t)V, 1);
    int rc = pv && Y && acc && mark && grown ? ELSA_OK : ELSA_ENOMEM;
    if (!rc) {
        /* closed to the default energy tolerance: nothing to repair */
        const double total = elsa_embed_closure_energy(t, theta, beta, pv);
        double top = 0;
        for (int32_t v = 0; v < V && total > 1e-24; v++)
            top = fmax(top, pv[v]);
        for (int32_t v = 0; v < V; v++)
            mark[v] = top > 0 && pv[v] > o.hot_fraction * top;
        for (int r = 0; r < o.rings; r++)
            grow(t, mark, grown);
        int32_t n = 0;
        for (int32_t v = 0; v < V; v++)
            n += mark[v];
        memcpy(Y, X, sizeof(double) * 3 * (size_t)V);
        for (int i = 0; i < o.smoothing && n > 0; i++)
            smooth(t, mark, Y, acc);
        /* the smoothed mesh's angles inside the patch, the stalled ones outside */
        elsa_mesh_bending_angles(t, Y, guess);
        for (int32_t e = 0; e < E; e++) {
            int32_t a = t->edges[2 * e], b = t->edges[2 * e + 1];
            if (isnan(guess[e]) || !(mark[a] && mark[b]))
                guess[e] = beta[e];
        }
        *patch = n;
    }
    elsa_free(pv);
    elsa_free(Y);
    elsa_free(acc);
    elsa_free(mark);
    elsa_free(grown);
    return rc;
}
