/* Tutorial 03: principal modes of edge-length vectors, and a walk along the
 * first one, every shape embedded by ONE reusable embedder.
 *
 *   tutorial_03 [OUTDIR]      (default .)
 *
 * Writes OUTDIR/03_faces.h5 and OUTDIR/03_pca_modes.png. */
#include <math.h>

#include "tutorial.h"

int main(int argc, char **argv)
{
    const char *out = tutorial_out_dir(argc, argv);
    elsa_context *ctx = elsa_context_alloc();
    char path[4200];

    /* 20 neutral faces: they differ only in the five identity parameters
     * the generator drew (width, nose, chin, cheeks, brow). */
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 20;
    fo.vertices = 1000;
    fo.expressions = 1u << ELSA_SYNTH_NEUTRAL;
    elsa_store *s = NULL;
    tutorial_path(path, sizeof path, out, "03_faces.h5");
    TRY(ctx, tutorial_faces_store(ctx, &fo, path, &s, NULL));
    const elsa_topology *t = elsa_store_topology(s);
    int64_t n = elsa_store_N(s);

    elsa_stats_selection *sel = NULL;
    elsa_stats_pca *p = NULL;
    elsa_stats_pca_options po = elsa_stats_pca_options_default();
    po.modes = 6;
    TRY(ctx, elsa_stats_selection_all(ctx, s, &sel));
    TRY(ctx, elsa_stats_pca_run(ctx, s, sel, &po, &p));
    printf("PCA of %lld x %d lengths (%s path):\n", (long long)p->n, p->E,
           p->method == ELSA_STATS_PCA_GRAM ? "Gram" : "covariance");

    /* Which true parameter does each mode follow?  Correlate its scores
     * with the labels the generator wrote. */
    const char *keys[5] = {"width", "nose", "chin", "cheeks", "brow"};
    double *score = malloc(sizeof(double) * (size_t)n), *truth = malloc(sizeof(double) * (size_t)n);
    char buf[ELSA_STORE_STRING_MAX];
    for (int32_t j = 0; j < p->k; j++) {
        int best = 0;
        double rbest = 0;
        for (int k = 0; k < 5; k++) {
            for (int64_t i = 0; i < n; i++) {
                score[i] = p->scores[i * p->k + j];
                TRY(ctx, elsa_store_label_get(ctx, s, keys[k], i, buf, sizeof buf));
                truth[i] = strtod(buf, NULL);
            }
            double r = elsa_stats_pearson(n, score, truth);
            if (fabs(r) > fabs(rbest))
                rbest = r, best = k;
        }
        /* a mode correlated weakly with every parameter follows none of them */
        printf("  mode %d: %5.1f%% of the variance (cumulative %5.1f%%), sd %.4f, ", j + 1,
               100 * p->explained[j], 100 * p->cumulative[j], sqrt(p->variances[j]));
        if (fabs(rbest) >= 0.5)
            printf("follows %-6s (r = %+.2f)\n", keys[best], rbest);
        else
            printf("follows none   (at most %s, r = %+.2f)\n", keys[best], rbest);
    }

    /* Walk mode 1 at -2, 0, +2 standard deviations: the shape point
     * m + c sqrt(lambda_1) phi_1 with the regressed bending angles as the
     * guess.  The embedder analyses the topology once for all three. */
    elsa_embed_plan *emb = NULL;
    TRY(ctx, elsa_embed_plan_alloc(ctx, t, NULL, &emb));
    double *L = malloc(sizeof(double) * (size_t)t->E), *beta = malloc(sizeof(double) * (size_t)t->E);
    double *Xref = malloc(sizeof(double) * 3 * (size_t)t->V);
    TRY(ctx, elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, 0, Xref));
    elsa_mesh *walk[3];
    elsa_render_item items[3];
    const char *captions[3] = {"mode 1: -2 sd", "mean", "mode 1: +2 sd"};
    for (int i = 0; i < 3; i++) {
        double c = (i - 1) * 2.0 * sqrt(p->variances[0]);
        elsa_stats_pca_shape(p, 1, &c, L, beta);
        TRY(ctx, elsa_store_row_mesh(ctx, s, 0, &walk[i])); /* faces; X overwritten */
        elsa_embed_result r;
        TRY(ctx, elsa_embed_plan_embed(ctx, emb, L, beta, Xref, walk[i]->X, &r));
        if (i == 0)
            printf("embedder analysis (once): %.3f s\n", r.seconds_analysis);
        printf("  %-14s closure %.1e  rms_rel %.1e  max_rel %.1e  %.3f s\n", captions[i],
               r.closure_energy, r.rms_rel, r.max_rel, r.seconds_total);
        items[i] = (elsa_render_item){.mesh = walk[i], .panel = i};
        elsa_render_palette(i == 1 ? 0 : 2, items[i].color);
    }

    elsa_render_options ro = elsa_render_options_default();
    ro.width = 800, ro.height = 300, ro.cols = 3, ro.captions = captions, ro.n_captions = 3;
    ro.view[0] = 1, ro.view[1] = 0.1, ro.view[2] = 0.7; /* from the side: nose, chin */
    tutorial_path(path, sizeof path, out, "03_pca_modes.png");
    TRY(ctx, tutorial_picture(ctx, path, items, 3, &ro));

    for (int i = 0; i < 3; i++)
        elsa_mesh_free(&walk[i]);
    free(L), free(beta), free(Xref), free(score), free(truth);
    elsa_embed_plan_free(&emb);
    elsa_stats_pca_free(&p);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return 0;
}
