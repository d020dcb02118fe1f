/* elsa conformal: the conformal morph -- lengths exp(k (u_i + u_j)/2) a_ij
 * embedded frame after frame with one embedder, each frame warm-started from
 * the previous one. */
#include "conformal/conformal.h"

#include <math.h>
#include <string.h>

#include "mesh/geometry.h"

struct elsa_conformal_morph {
    const elsa_topology *t;
    const double *u;
    double *a;      /* E: lengths of X0 */
    double *L;      /* E: the current frame's lengths */
    double *beta;   /* E: bending angles of the previous frame */
    double *btry;   /* E: work */
    double *Xprev;  /* V x 3: the previous frame (X0 at first) */
    uint8_t *clamped;
    double *dbeta;  /* E: beta_end - beta_0 (on the circle), or NULL */
    double *beta0;  /* E: bending angles of X0 (with dbeta) */
    elsa_embed_plan *emb;
};

void elsa_conformal_morph_free(elsa_conformal_morph **m)
{
    if (!m || !*m)
        return;
    elsa_free((*m)->a);
    elsa_free((*m)->L);
    elsa_free((*m)->beta);
    elsa_free((*m)->btry);
    elsa_free((*m)->Xprev);
    elsa_free((*m)->clamped);
    elsa_free((*m)->dbeta);
    elsa_free((*m)->beta0);
    elsa_embed_plan_free(&(*m)->emb);
    elsa_free(*m);
    *m = NULL;
}

int elsa_conformal_morph_alloc(elsa_context *ctx, const elsa_topology *t, const double *X0,
                               const double *u, const double *X1,
                               const elsa_embed_options *opts, elsa_conformal_morph **out)
{
    if (!t || !X0 || !u || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal morph: NULL argument");
    for (int32_t i = 0; i < t->V; i++)
        if (!isfinite(u[i]))
            return elsa_error(ctx, ELSA_EINPUT, "conformal morph: factor u[%d] = %g is not "
                              "finite", i, u[i]);
    elsa_conformal_morph *m = elsa_malloc(ctx, 1, sizeof *m);
    if (!m)
        return ELSA_ENOMEM;
    size_t E = (size_t)t->E;
    m->t = t;
    m->u = u;
    m->a = elsa_malloc(ctx, E, sizeof(double));
    m->L = elsa_malloc(ctx, E, sizeof(double));
    m->beta = elsa_malloc(ctx, E, sizeof(double));
    m->btry = elsa_malloc(ctx, E, sizeof(double));
    m->Xprev = elsa_malloc(ctx, 3 * (size_t)t->V, sizeof(double));
    m->clamped = elsa_malloc(ctx, E, 1);
    if (!m->a || !m->L || !m->beta || !m->btry || !m->Xprev || !m->clamped) {
        elsa_conformal_morph_free(&m);
        return ELSA_ENOMEM;
    }
    elsa_mesh_edge_lengths(t, X0, m->a);
    elsa_mesh_bending_angles(t, X0, m->beta);
    memcpy(m->Xprev, X0, sizeof(double) * 3 * (size_t)t->V);
    if (X1) {
        m->dbeta = elsa_malloc(ctx, E, sizeof(double));
        m->beta0 = elsa_malloc(ctx, E, sizeof(double));
        if (!m->dbeta || !m->beta0) {
            elsa_conformal_morph_free(&m);
            return ELSA_ENOMEM;
        }
        memcpy(m->beta0, m->beta, sizeof(double) * E);
        elsa_mesh_bending_angles(t, X1, m->dbeta);
        for (size_t e = 0; e < E; e++) /* on the circle: the nearest representative */
            m->dbeta[e] = isfinite(m->dbeta[e]) ? remainder(m->dbeta[e] - m->beta[e], 2 * M_PI) : 0;
    }
    int rc = elsa_embed_plan_alloc(ctx, t, opts, &m->emb);
    if (rc) {
        elsa_conformal_morph_free(&m);
        return rc;
    }
    *out = m;
    return ELSA_OK;
}

/* Shortens the longest side of every face violating a triangle inequality
 * to (1 - 1e-6) times the other two, until none does (at most 100 passes). */
static void clamp(const elsa_topology *t, double *L, uint8_t *changed, int32_t *n_changed,
                  double *max_rel, const double *orig)
{
    memset(changed, 0, (size_t)t->E);
    for (int pass = 0; pass < 100; pass++) {
        int any = 0;
        for (int32_t f = 0; f < t->F; f++) {
            const int32_t *fe = t->face_edges + 3 * f;
            int s = 0;
            for (int k = 1; k < 3; k++)
                if (L[fe[k]] > L[fe[s]])
                    s = k;
            double others = L[fe[(s + 1) % 3]] + L[fe[(s + 2) % 3]];
            if (L[fe[s]] >= others) {
                L[fe[s]] = (1 - 1e-6) * others;
                changed[fe[s]] = 1;
                any = 1;
            }
        }
        if (!any)
            break;
    }
    *n_changed = 0;
    *max_rel = 0;
    for (int32_t e = 0; e < t->E; e++)
        if (changed[e]) {
            (*n_changed)++;
            *max_rel = fmax(*max_rel, (orig[e] - L[e]) / orig[e]);
        }
}

int elsa_conformal_morph_frame(elsa_context *ctx, elsa_conformal_morph *m, double k,
                               int violation, double *X, elsa_conformal_frame *frame)
{
    elsa_conformal_frame fr;
    memset(&fr, 0, sizeof fr);
    fr.k = k;
    if (frame)
        *frame = fr;
    if (!m || !X)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal morph: NULL argument");
    if (!isfinite(k))
        return elsa_error(ctx, ELSA_EUSAGE, "conformal morph: k = %g is not finite", k);
    if (violation != ELSA_CONFORMAL_REFUSE && violation != ELSA_CONFORMAL_CLAMP)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal morph: unknown violation mode %d",
                          violation);
    const elsa_topology *t = m->t;
    elsa_conformal_lengths(t, m->a, m->u, k, m->L);
    int32_t bad = 0;
    int rc = elsa_mesh_lengths_check(ctx, t, m->L, &bad);
    fr.bad_faces = bad;
    if (rc) {
        if (violation == ELSA_CONFORMAL_REFUSE || rc != ELSA_EINPUT) {
            if (frame)
                *frame = fr;
            return elsa_error_prefix(ctx, "frame k = %g: %d face%s: ", k, bad,
                                     bad == 1 ? "" : "s");
        }
        elsa_context_clear(ctx);
        elsa_conformal_lengths(t, m->a, m->u, k, m->btry);
        clamp(t, m->L, m->clamped, &fr.clamped_edges, &fr.clamp_max_rel, m->btry);
    }
    if (m->dbeta) /* the blend (1 - k) beta_0 + k beta_1 on the circle */
        for (int32_t e = 0; e < t->E; e++)
            m->btry[e] = m->beta0[e] + k * m->dbeta[e];
    else
        memcpy(m->btry, m->beta, sizeof(double) * (size_t)t->E);
    rc = elsa_embed_plan_embed(ctx, m->emb, m->L, m->btry, m->Xprev, X, &fr.embed);
    if (frame)
        *frame = fr;
    if (rc)
        return elsa_error_prefix(ctx, "frame k = %g: ", k);
    memcpy(m->beta, m->btry, sizeof(double) * (size_t)t->E);
    memcpy(m->Xprev, X, sizeof(double) * 3 * (size_t)t->V);
    return ELSA_OK;
}
