/* Tutorial 05: an expression as a vector in edge-length space -- the mean
 * happy-minus-neutral difference, added to the mean neutral face and to one
 * person's neutral face (the paper's Figs. 6 and 10).
 *
 *   tutorial_05 [OUTDIR]      (default .)
 *
 * Writes OUTDIR/05_faces.h5 and OUTDIR/05_expressions.png. */
#include <math.h>

#include "tutorial.h"

/* Embeds lengths L from the guess beta into a copy of ref (its faces, and
 * its positions as the reference the result is aligned to). */
static elsa_mesh *embed(elsa_context *ctx, elsa_embed_plan *emb, const elsa_mesh *ref,
                        const double *L, double *beta, const char *what)
{
    elsa_mesh *m = NULL;
    elsa_embed_result r;
    TRY(ctx, elsa_mesh_copy(ctx, ref, &m));
    TRY(ctx, elsa_embed_plan_embed(ctx, emb, L, beta, ref->X, m->X, &r));
    printf("  %-22s closure %.1e  rms_rel %.1e  max_rel %.1e\n", what, r.closure_energy,
           r.rms_rel, r.max_rel);
    return m;
}

/* The relative change of m's edge lengths against L0, averaged onto faces. */
static double *change(const elsa_topology *t, const elsa_mesh *m, const double *L0)
{
    double *l = malloc(sizeof(double) * (size_t)t->E), *face = malloc(sizeof(double) * (size_t)t->F);
    elsa_mesh_edge_lengths(t, m->X, l);
    for (int32_t e = 0; e < t->E; e++)
        l[e] = (l[e] - L0[e]) / L0[e];
    elsa_render_edge_to_face(t, l, face);
    free(l);
    return face;
}

int main(int argc, char **argv)
{
    const char *out = tutorial_out_dir(argc, argv);
    elsa_context *ctx = elsa_context_alloc();
    char path[4200];

    /* Twelve people, each neutral and happy (smiling at their own intensity). */
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 12;
    fo.vertices = 1000;
    fo.expressions = 1u << ELSA_SYNTH_NEUTRAL | 1u << ELSA_SYNTH_HAPPY;
    elsa_store *s = NULL;
    tutorial_path(path, sizeof path, out, "05_faces.h5");
    TRY(ctx, tutorial_faces_store(ctx, &fo, path, &s, NULL));
    const elsa_topology *t = elsa_store_topology(s);
    int32_t E = t->E;

    /* delta = mean over subjects of (happy - neutral) lengths, paired by the
     * subject label. */
    elsa_stats_expression_options xo = elsa_stats_expression_options_default();
    xo.from = "neutral", xo.to = "happy";
    elsa_stats_expression *x = NULL;
    TRY(ctx, elsa_stats_expression_run(ctx, s, &xo, &x));
    double dn = 0, ln = 0;
    for (int32_t e = 0; e < E; e++)
        dn += x->delta[e] * x->delta[e], ln += x->from_mean[e] * x->from_mean[e];
    printf("delta from %lld subjects: |delta| = %.4f = %.2f%% of |mean neutral|\n",
           (long long)x->n_pairs, sqrt(dn), 100 * sqrt(dn / ln));

    /* Shape points: the mean neutral, and the mean neutral + delta; the
     * angle guesses follow the same way. */
    double *L = malloc(sizeof(double) * (size_t)E), *beta = malloc(sizeof(double) * (size_t)E);
    elsa_embed_plan *emb = NULL;
    elsa_mesh *ref = NULL, *shown[5];
    TRY(ctx, elsa_embed_plan_alloc(ctx, t, NULL, &emb));
    TRY(ctx, elsa_store_row_mesh(ctx, s, x->from_row[0], &ref));
    printf("embedded:\n");
    memcpy(L, x->from_mean, sizeof(double) * (size_t)E);
    memcpy(beta, x->from_bending, sizeof(double) * (size_t)E);
    shown[0] = embed(ctx, emb, ref, L, beta, "mean neutral");
    for (int32_t e = 0; e < E; e++) {
        L[e] = x->from_mean[e] + x->delta[e];
        beta[e] = elsa_interp_unwrap(x->from_bending[e] + x->bending_delta[e], 0.0);
    }
    shown[1] = embed(ctx, emb, ref, L, beta, "mean neutral + delta");

    /* One person: their own neutral face + delta, next to their real smile. */
    int64_t row, happy_row;
    TRY(ctx, elsa_stats_expression_subject(ctx, s, &xo, "s0003", L, beta, &row));
    TRY(ctx, elsa_store_row_mesh(ctx, s, row, &shown[2]));
    for (int32_t e = 0; e < E; e++) {
        L[e] += x->delta[e];
        beta[e] = elsa_interp_unwrap(beta[e] + x->bending_delta[e], 0.0);
    }
    shown[3] = embed(ctx, emb, shown[2], L, beta, "s0003 neutral + delta");
    TRY(ctx, elsa_store_row_index(ctx, s, "s0003_happy", &happy_row));
    TRY(ctx, elsa_store_row_mesh(ctx, s, happy_row, &shown[4]));

    /* How close is the synthesised smile to the real one, in edge lengths,
     * compared with how far the real smile is from neutral? */
    double *Lh = malloc(sizeof(double) * (size_t)E), *Ln = malloc(sizeof(double) * (size_t)E);
    TRY(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, happy_row, Lh));
    TRY(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, row, Ln));
    double miss = 0, move = 0;
    for (int32_t e = 0; e < E; e++)
        miss += (L[e] - Lh[e]) * (L[e] - Lh[e]), move += (Ln[e] - Lh[e]) * (Ln[e] - Lh[e]);
    printf("s0003: |neutral + delta - real happy| = %.4f, |neutral - real happy| = %.4f\n",
           sqrt(miss), sqrt(move));

    /* The smiles coloured by how much they stretch (red) or shorten (blue)
     * each edge against the neutral face they were made from. */
    double *scalar[5] = {NULL, change(t, shown[1], x->from_mean), NULL, change(t, shown[3], Ln),
                         change(t, shown[4], Ln)};
    elsa_render_item items[5];
    const char *captions[5] = {"mean", "mean+delta", "s0003", "+delta", "real smile"};
    for (int i = 0; i < 5; i++) {
        items[i] = (elsa_render_item){.mesh = shown[i], .panel = i, .scalar = scalar[i]};
        items[i].scalar_kind = scalar[i] ? ELSA_RENDER_SCALAR_FACE : ELSA_RENDER_SCALAR_NONE;
        elsa_render_palette(0, items[i].color);
    }
    elsa_render_options ro = elsa_render_options_default();
    ro.width = 800, ro.height = 300, ro.cols = 5, ro.captions = captions, ro.n_captions = 5;
    ro.view[0] = 0.4, ro.view[1] = 0.1, ro.view[2] = 1;
    ro.colormap = ELSA_RENDER_COOLWARM, ro.colorbar = 1, ro.colorbar_label = "dl/l";
    tutorial_path(path, sizeof path, out, "05_expressions.png");
    TRY(ctx, tutorial_picture(ctx, path, items, 5, &ro));

    for (int i = 0; i < 5; i++)
        elsa_mesh_free(&shown[i]), free(scalar[i]);
    elsa_mesh_free(&ref);
    free(L), free(beta), free(Lh), free(Ln);
    elsa_embed_plan_free(&emb);
    elsa_stats_expression_free(&x);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return 0;
}
