/* elsa synth: subjects composed from the ICT face model (linear). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "synth_internal.h"

typedef struct ict_state {
    int32_t n_id;       /* identity modes */
    double *neutral;    /* V x 3 */
    double *identity;   /* n_id x V x 3: identity_i - neutral */
    double *expr;       /* 3 x V x 3: summed expression deltas (neutral: zero) */
    double *w;          /* subjects x n_id */
    double *intensity;  /* subjects x 3 */
    int expr_list[3];
    int n_expr;
} ict_state;

static void free_ict_state(void *p)
{
    ict_state *st = p;
    if (!st)
        return;
    elsa_free(st->neutral);
    elsa_free(st->identity);
    elsa_free(st->expr);
    elsa_free(st->w);
    elsa_free(st->intensity);
    elsa_free(st);
}

const char *elsa_synth_ict_default_model(void)
{
    struct stat sb;
    if (stat(ELSA_ICT_MODEL_INSTALLED, &sb) == 0)
        return ELSA_ICT_MODEL_INSTALLED;
    return ELSA_ICT_MODEL_SOURCE;
}

elsa_synth_ict_options elsa_synth_ict_options_default(void)
{
    elsa_synth_ict_options o = {.seed = 1, .model = NULL, .subjects = 10,
                                .identities = 0, .expressions = 7u, .intensity_min = 0.5,
                                .intensity_max = 1.0};
    return o;
}

int32_t elsa_synth_ict_identities(const elsa_synth_set *s)
{
    if (!s || strcmp(s->kind, "ict") || !s->priv->state)
        return 0;
    return ((const ict_state *)s->priv->state)->n_id;
}

int elsa_synth_ict_compose(elsa_context *ctx, const elsa_synth_set *s, const double *w,
                           int expression, double t, double *X)
{
    if (!s || strcmp(s->kind, "ict") || !s->priv->state)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: not an ict set");
    if (!elsa_synth_expression_name(expression))
        return elsa_error(ctx, ELSA_EUSAGE, "synth: unknown expression %d", expression);
    const ict_state *st = s->priv->state;
    size_t n3 = (size_t)s->V * 3;
    memcpy(X, st->neutral, n3 * sizeof *X);
    for (int32_t i = 0; w && i < st->n_id; i++) {
        const double wi = w[i], *D = st->identity + (size_t)i * n3;
        if (wi != 0)
            for (size_t j = 0; j < n3; j++)
                X[j] += wi * D[j];
    }
    if (expression != ELSA_SYNTH_NEUTRAL && t != 0) {
        const double *D = st->expr + (size_t)expression * n3;
        for (size_t j = 0; j < n3; j++)
            X[j] += t * D[j];
    }
    return ELSA_OK;
}

static int ict_positions(elsa_context *ctx, const elsa_synth_set *s, int32_t i, double *X)
{
    const ict_state *st = s->priv->state;
    int32_t subj = i / st->n_expr;
    int e = st->expr_list[i % st->n_expr];
    return elsa_synth_ict_compose(ctx, s, st->w + (size_t)subj * st->n_id, e,
                                  st->intensity[3 * subj + e], X);
}

int elsa_synth_ict(elsa_context *ctx, const elsa_synth_ict_options *opts, elsa_synth_set **out)
{
    elsa_synth_ict_options o = opts ? *opts : elsa_synth_ict_options_default();
    if (!o.model || !*o.model)
        o.model = elsa_synth_ict_default_model();
    if (o.subjects < 1 || o.subjects > 100000)
        return elsa_error(ctx, ELSA_EUSAGE, "subjects %d out of range [1, 100000]", o.subjects);
    if (o.identities < 0 || o.identities > 1000)
        return elsa_error(ctx, ELSA_EUSAGE, "identities %d out of range [0, 1000]",
                          o.identities);
    if ((o.expressions & 7u) == 0 || (o.expressions & ~7u))
        return elsa_error(ctx, ELSA_EUSAGE, "expressions: choose from neutral, happy, angry");
    if (!(o.intensity_min >= 0 && o.intensity_min <= o.intensity_max && o.intensity_max <= 2))
        return elsa_error(ctx, ELSA_EUSAGE, "intensity range [%g, %g] not within [0, 2]",
                          o.intensity_min, o.intensity_max);
    ict_model *model = NULL;
    int rc = ict_model_open(ctx, o.model, o.identities, &model);
    if (rc)
        return rc;
    int32_t n_id = ict_model_identities(model);
    if (o.identities)
        n_id = o.identities;
    const elsa_mesh *neutral = ict_model_neutral(model);
    double *X = elsa_malloc(ctx, 3 * (size_t)neutral->V, sizeof *X);
    if (!X) {
        ict_model_close(&model);
        return ELSA_ENOMEM;
    }
    int32_t V = neutral->V, F = neutral->F;
    size_t n3 = (size_t)V * 3;
    int ne = 0, expr[3];
    for (int e = 0; e < 3; e++)
        if (o.expressions & (1u << e))
            expr[ne++] = e;
    const char *keys[3 + 1000];
    char keybuf[1000][16];
    keys[0] = "subject", keys[1] = "expression", keys[2] = "intensity";
    for (int32_t i = 0; i < n_id; i++) {
        snprintf(keybuf[i], sizeof keybuf[i], "w%02d", i);
        keys[3 + i] = keybuf[i];
    }
    elsa_synth_set *s = NULL;
    ict_state *st = NULL;
    if ((rc = synth_set_alloc(ctx, "ict", o.subjects * ne, V, F, 3 + n_id, keys, 0, &s)))
        goto fail;
    if (!(st = elsa_malloc(ctx, 1, sizeof *st))) {
        rc = ELSA_ENOMEM;
        goto fail;
    }
    s->priv->state = st;
    s->priv->free_state = free_ict_state;
    s->priv->positions = ict_positions;
    st->n_id = n_id;
    memcpy(st->expr_list, expr, sizeof expr);
    st->n_expr = ne;
    memcpy(s->faces, neutral->faces, sizeof(int32_t) * 3 * (size_t)F);
    st->neutral = elsa_malloc(ctx, n3, sizeof(double));
    if (!st->neutral) {
        rc = ELSA_ENOMEM;
        goto fail;
    }
    memcpy(st->neutral, neutral->X, n3 * sizeof(double));
    st->identity = elsa_malloc(ctx, (size_t)(n_id ? n_id : 1) * n3, sizeof(double));
    st->expr = elsa_malloc(ctx, 3 * n3, sizeof(double));
    st->w = elsa_malloc(ctx, (size_t)o.subjects * (size_t)(n_id ? n_id : 1), sizeof(double));
    st->intensity = elsa_malloc(ctx, (size_t)o.subjects * 3, sizeof(double));
    if (!st->identity || !st->expr || !st->w || !st->intensity) {
        rc = ELSA_ENOMEM;
        goto fail;
    }
    for (int32_t i = 0; i < n_id; i++) {
        char name[32];
        snprintf(name, sizeof name, "identity%03d", i);
        if ((rc = ict_model_shape(ctx, model, name, X)))
            goto fail;
        double *D = st->identity + (size_t)i * n3;
        for (size_t j = 0; j < n3; j++)
            D[j] = X[j] - st->neutral[j];
    }
    static const char *const happy[] = {"mouthSmile_L", "mouthSmile_R", "cheekSquint_L",
                                        "cheekSquint_R", NULL};
    static const char *const angry[] = {"browDown_L",  "browDown_R",   "noseSneer_L",
                                        "noseSneer_R", "mouthFrown_L", "mouthFrown_R", NULL};
    const char *const *lists[3] = {NULL, happy, angry};
    for (int e = 1; e < 3; e++) {
        if (!(o.expressions & (1u << e)))
            continue; /* read only what is used */
        double *D = st->expr + (size_t)e * n3;
        for (const char *const *nm = lists[e]; *nm; nm++) {
            if ((rc = ict_model_shape(ctx, model, *nm, X)))
                goto fail;
            for (size_t j = 0; j < n3; j++)
                D[j] += X[j] - st->neutral[j];
        }
    }
    elsa_rng rng;
    elsa_rng_seed(&rng, o.seed);
    for (int32_t j = 0; j < o.subjects; j++) {
        for (int32_t i = 0; i < n_id; i++)
            st->w[(size_t)j * n_id + i] = elsa_rng_normal(&rng);
        st->intensity[3 * j] = 0;
        for (int e = 1; e < 3; e++)
            st->intensity[3 * j + e] =
                o.intensity_min + (o.intensity_max - o.intensity_min) * elsa_rng_uniform(&rng);
    }
    for (int32_t i = 0; i < s->n && !rc; i++) {
        int32_t j = i / ne;
        int e = expr[i % ne];
        const char *en = elsa_synth_expression_name(e);
        if (!(rc = synth_set_name(ctx, s, i, "s%04d_%s", j, en)) &&
            !(rc = synth_set_value(ctx, s, i, 0, "s%04d", j)) &&
            !(rc = synth_set_value(ctx, s, i, 1, "%s", en)))
            rc = synth_set_value(ctx, s, i, 2, "%.17g", st->intensity[3 * j + e]);
        for (int32_t k = 0; k < n_id && !rc; k++)
            rc = synth_set_value(ctx, s, i, 3 + k, "%.17g", st->w[(size_t)j * n_id + k]);
    }
    if (rc)
        goto fail;
    s->genus = -1; /* as the model: not checked */
    s->boundary_loops = -1;
    snprintf(s->note, sizeof s->note,
             "%d ICT faces (%d subject%s x %d expression%s, %d identity mode%s): V %d F %d",
             s->n, o.subjects, o.subjects == 1 ? "" : "s", ne, ne == 1 ? "" : "s", n_id,
             n_id == 1 ? "" : "s", V, F);
    elsa_free(X);
    ict_model_close(&model);
    *out = s;
    return ELSA_OK;
fail:
    elsa_free(X);
    ict_model_close(&model);
    elsa_synth_set_free(&s);
    return rc;
}
