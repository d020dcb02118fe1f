/* elsa mesh: container allocation and basic validation. */
#include "mesh/mesh.h"

#include <math.h>
#include <string.h>

int elsa_mesh_alloc(elsa_context *ctx, int32_t V, int32_t F, elsa_mesh **out)
{
    if (V < 0 || F < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "mesh size V=%d F=%d is negative", V, F);
    elsa_mesh *m = elsa_malloc(ctx, 1, sizeof *m);
    if (!m)
        return ELSA_ENOMEM;
    m->V = V;
    m->F = F;
    m->X = elsa_malloc(ctx, (size_t)V * 3, sizeof(double));
    m->faces = elsa_malloc(ctx, (size_t)F * 3, sizeof(int32_t));
    if (!m->X || !m->faces) {
        elsa_mesh_free(&m);
        return ELSA_ENOMEM;
    }
    *out = m;
    return ELSA_OK;
}

int elsa_mesh_copy(elsa_context *ctx, const elsa_mesh *m, elsa_mesh **out)
{
    elsa_mesh *c = NULL;
    int rc = elsa_mesh_alloc(ctx, m->V, m->F, &c);
    if (rc)
        return rc;
    memcpy(c->X, m->X, sizeof(double) * 3 * (size_t)m->V);
    memcpy(c->faces, m->faces, sizeof(int32_t) * 3 * (size_t)m->F);
    *out = c;
    return ELSA_OK;
}

void elsa_mesh_free(elsa_mesh **m)
{
    if (!m || !*m)
        return;
    elsa_free((*m)->X);
    elsa_free((*m)->faces);
    elsa_free(*m);
    *m = NULL;
}

int elsa_mesh_check(elsa_context *ctx, const elsa_mesh *m)
{
    for (int32_t i = 0; i < m->V; i++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(m->X[3 * i + k]))
                return elsa_error(ctx, ELSA_EINPUT, "vertex %d has a non-finite coordinate (%g)",
                                  i, m->X[3 * i + k]);
    for (int32_t f = 0; f < m->F; f++) {
        const int32_t *t = m->faces + 3 * f;
        for (int k = 0; k < 3; k++)
            if (t[k] < 0 || t[k] >= m->V)
                return elsa_error(ctx, ELSA_EINPUT,
                                  "face %d refers to vertex %d, outside 0..%d", f, t[k], m->V - 1);
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            return elsa_error(ctx, ELSA_EINPUT, "face %d (%d %d %d) repeats a vertex", f, t[0],
                              t[1], t[2]);
    }
    return ELSA_OK;
}

int elsa_mesh_same_connectivity(const elsa_mesh *a, const elsa_mesh *b, int32_t *first_face)
{
    if (a->V != b->V || a->F != b->F)
        return 1;
    for (int32_t f = 0; f < a->F; f++)
        if (memcmp(a->faces + 3 * f, b->faces + 3 * f, 3 * sizeof(int32_t))) {
            if (first_face)
                *first_face = f;
            return 2;
        }
    return 0;
}
