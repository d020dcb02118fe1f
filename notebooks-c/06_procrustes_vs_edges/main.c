/* Tutorial 06: distances between shapes two ways -- in edge-length space
 * (no alignment needed) and after Procrustes alignment of the vertices --
 * and how well they agree.
 *
 *   tutorial_06 [OUTDIR]      (default .)
 *
 * Writes OUTDIR/06_faces.h5, OUTDIR/06_pairs.csv, OUTDIR/06_procrustes_vs_edges.png
 * and, when gnuplot is installed, OUTDIR/06_scatter.png (+ .gp). */
#include "tutorial.h"

int main(int argc, char **argv)
{
    const char *out = tutorial_out_dir(argc, argv);
    elsa_context *ctx = elsa_context_alloc();
    char path[4200], png[4200];

    /* Eight people with three expressions each: 24 faces. */
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 8;
    fo.vertices = 1000;
    elsa_store *s = NULL;
    elsa_synth_set *set = NULL;
    tutorial_path(path, sizeof path, out, "06_faces.h5");
    TRY(ctx, tutorial_faces_store(ctx, &fo, path, &s, &set));
    int64_t n = elsa_store_N(s);
    int32_t V = elsa_store_V(s);
    double *A = malloc(sizeof(double) * (size_t)(n * n)), *B = malloc(sizeof(double) * (size_t)(n * n));

    /* A: ||L_i - L_j|| over the edge-length vectors, by the Gram trick. */
    elsa_stats_selection *sel = NULL;
    elsa_stats_data *d = NULL;
    TRY(ctx, elsa_stats_selection_all(ctx, s, &sel));
    TRY(ctx, elsa_stats_data_load(ctx, s, sel, NULL, &d));
    TRY(ctx, elsa_stats_distance_matrix(ctx, d, NULL, A, NULL));

    /* B: RMS distance between corresponding vertices after the best
     * rotation and translation (Procrustes, no scaling). */
    elsa_procrustes_set *ps = NULL;
    double *X = malloc(sizeof(double) * 3 * (size_t)V);
    TRY(ctx, elsa_procrustes_set_alloc(ctx, n, V, 3, &ps));
    for (int64_t i = 0; i < n; i++) {
        TRY(ctx, elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, i, X));
        TRY(ctx, elsa_procrustes_set_put(ctx, ps, i, X));
    }
    TRY(ctx, elsa_procrustes_distance_matrix(ctx, ps, ELSA_PROCRUSTES_RMS, 0, B));

    /* Rank correlation over the n (n - 1) / 2 pairs, with a Mantel test. */
    elsa_stats_comparison cr;
    TRY(ctx, elsa_stats_compare(ctx, n, A, B, 999, 1, 1, &cr));
    printf("%lld faces, %lld pairs: Spearman %.3f, Pearson %.3f, Mantel p = %.3f (%lld "
           "permutations); same nearest neighbour for %lld of %lld faces\n",
           (long long)n, (long long)cr.pairs, cr.spearman, cr.pearson, cr.mantel_p,
           (long long)cr.permutations, (long long)cr.nearest_same, (long long)n);

    /* Every pair, classed by what the two faces share, for a scatter plot. */
    tutorial_path(path, sizeof path, out, "06_pairs.csv");
    FILE *f = fopen(path, "w");
    if (!f)
        return perror(path), 4;
    fprintf(f, "edge_length,procrustes_rms,pair\n");
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++) {
            int same_subject = !strcmp(elsa_synth_set_label(set, (int32_t)i, "subject"),
                                       elsa_synth_set_label(set, (int32_t)j, "subject"));
            int same_expr = !strcmp(elsa_synth_set_label(set, (int32_t)i, "expression"),
                                    elsa_synth_set_label(set, (int32_t)j, "expression"));
            fprintf(f, "%.9g,%.9g,%s\n", A[i * n + j], B[i * n + j],
                    same_subject ? "same_person" : same_expr ? "same_expression" : "neither");
        }
    fclose(f);
    if (elsa_plot_available()) {
        elsa_plot_options po = elsa_plot_options_default();
        po.x = "edge_length", po.y = "procrustes_rms", po.color_by = "pair";
        po.xlabel = "edge-length distance", po.ylabel = "Procrustes RMS distance";
        po.width = 800, po.height = 400;
        tutorial_path(png, sizeof png, out, "06_scatter.png");
        TRY(ctx, elsa_plot_scatter(ctx, path, png, &po));
        printf("wrote %s\n", png);
    }

    /* Face 0 and its nearest face by either measure: L = edge lengths,
     * P = Procrustes. */
    int64_t pick[3] = {0, 1, 1};
    for (int64_t j = 1; j < n; j++) {
        if (A[j] < A[pick[1]])
            pick[1] = j;
        if (B[j] < B[pick[2]])
            pick[2] = j;
    }
    const char *what[3] = {"query", "L:", "P:"};
    char captions[3][64];
    const char *caption_ptr[3];
    elsa_mesh *m[3];
    elsa_render_item items[3];
    for (int i = 0; i < 3; i++) {
        TRY(ctx, elsa_store_row_mesh(ctx, s, pick[i], &m[i]));
        snprintf(captions[i], sizeof captions[i], "%s %s", what[i], set->names[pick[i]]);
        caption_ptr[i] = captions[i];
        printf("  %-5s %-14s edge-length distance %.4f, Procrustes RMS %.4f\n", what[i],
               set->names[pick[i]], A[pick[i]], B[pick[i]]);
        items[i] = (elsa_render_item){.mesh = m[i], .panel = i};
        elsa_render_palette(i, items[i].color);
    }
    elsa_render_options ro = elsa_render_options_default();
    ro.width = 800, ro.height = 300, ro.cols = 3, ro.captions = caption_ptr, ro.n_captions = 3;
    ro.view[0] = 0.4, ro.view[1] = 0.1, ro.view[2] = 1;
    tutorial_path(png, sizeof png, out, "06_procrustes_vs_edges.png");
    TRY(ctx, tutorial_picture(ctx, png, items, 3, &ro));

    for (int i = 0; i < 3; i++)
        elsa_mesh_free(&m[i]);
    free(A), free(B), free(X);
    elsa_procrustes_set_free(&ps);
    elsa_stats_data_free(&d);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
    return 0;
}
