/* Tutorial 02: the mean shape is the mean of the edge-length vectors,
 * turned back into a mesh by the embedder.
 *
 *   tutorial_02 [OUTDIR]      (default .)
 *
 * Writes OUTDIR/02_faces.h5, OUTDIR/02_mean.obj and OUTDIR/02_mean_shape.png. */
#include <math.h>
#include <string.h>

#include "tutorial.h"

int main(int argc, char **argv)
{
    const char *out = tutorial_out_dir(argc, argv);
    elsa_context *ctx = elsa_context_alloc();
    char path[4200];

    /* Ten synthetic people, each with a neutral and a happy face. */
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 10;
    fo.vertices = 1000;
    fo.expressions = 1u << ELSA_SYNTH_NEUTRAL | 1u << ELSA_SYNTH_HAPPY;
    elsa_store *s = NULL;
    tutorial_path(path, sizeof path, out, "02_faces.h5");
    TRY(ctx, tutorial_faces_store(ctx, &fo, path, &s, NULL));
    const elsa_topology *t = elsa_store_topology(s);

    /* The mean of the neutral rows only: a selection by label. */
    const char *where[] = {"expression=neutral"};
    elsa_stats_selection *sel = NULL;
    elsa_stats_mean *mean = NULL;
    TRY(ctx, elsa_stats_selection_alloc(ctx, s, 1, where, &sel));
    TRY(ctx, elsa_stats_mean_run(ctx, s, sel, NULL, &mean));
    char nearest[ELSA_STORE_STRING_MAX];
    TRY(ctx, elsa_store_row_name(ctx, s, mean->nearest_row, nearest, sizeof nearest));
    printf("mean of %lld of %lld rows (%s); nearest row %s at distance %.4f\n",
           (long long)mean->n, (long long)elsa_store_N(s), where[0], nearest,
           mean->nearest_distance);

    /* Embed the mean as a target of the rows it averages: the embedder starts
     * from the rows nearest in length space or the circular mean of their
     * bending angles, whichever comes nearer to closing, and judges the
     * result by them (outside: edges bent beyond their range; their
     * self-intersections).  The nearest face is the reference the result is
     * aligned to. */
    elsa_stats_examples *examples = NULL;
    elsa_embed_plan *emb = NULL;
    elsa_embed_target target;
    elsa_mesh *m = NULL;
    TRY(ctx, elsa_stats_examples_alloc(ctx, s, sel, 0, 1, &examples));
    TRY(ctx, elsa_store_row_mesh(ctx, s, mean->nearest_row, &m)); /* template faces */
    double *Xref = malloc(sizeof(double) * 3 * (size_t)t->V);
    memcpy(Xref, m->X, sizeof(double) * 3 * (size_t)t->V);
    TRY(ctx, elsa_stats_examples_target(ctx, examples, s, mean->lengths, mean->bending, Xref,
                                        &target));
    TRY(ctx, elsa_embed_plan_alloc(ctx, t, NULL, &emb));
    elsa_embed_result r;
    TRY(ctx, elsa_embed_plan_embed_target(ctx, emb, &target, NULL, m->X, &r));
    char why[256];
    elsa_embed_result_usable(&r, why, sizeof why);
    printf("embedded mean: closure energy %.2e (stop: %s), rms_rel %.2e, max_rel %.2e, "
           "outside %.2g%%, %lld self-intersecting face pairs (the rows at most %lld): %s\n",
           r.closure_energy, elsa_embed_stop_reason_name(r.dihedral.stop), r.rms_rel, r.max_rel,
           100 * r.outside, (long long)r.self_intersections, (long long)r.example_intersections,
           why);
    tutorial_path(path, sizeof path, out, "02_mean.obj");
    TRY(ctx, elsa_mesh_write(ctx, path, m, NULL));

    /* For comparison: the average of the vertex positions (the faces share
     * one frame here) does not have the mean lengths. */
    double *Xavg = calloc(3 * (size_t)t->V, sizeof(double));
    for (int64_t i = 0; i < sel->n; i++) {
        TRY(ctx, elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, sel->rows[i], Xref));
        for (int64_t j = 0; j < 3 * (int64_t)t->V; j++)
            Xavg[j] += Xref[j] / (double)sel->n;
    }
    double rms_avg, max_avg;
    elsa_embed_length_errors(t, Xavg, mean->lengths, &rms_avg, &max_avg, NULL, NULL);
    printf("vertex average against the mean lengths: rms_rel %.2e, max_rel %.2e\n", rms_avg,
           max_avg);

    /* Four of the faces and the mean, one camera for all. */
    elsa_mesh *faces[4];
    elsa_render_item items[5];
    const char *captions[5] = {"s0000", "s0001", "s0002", "s0003", "mean of 10"};
    for (int i = 0; i < 4; i++) {
        TRY(ctx, elsa_store_row_mesh(ctx, s, sel->rows[i], &faces[i]));
        items[i] = (elsa_render_item){.mesh = faces[i], .panel = i};
        elsa_render_palette(0, items[i].color);
    }
    items[4] = (elsa_render_item){.mesh = m, .panel = 4};
    elsa_render_palette(1, items[4].color);
    elsa_render_options ro = elsa_render_options_default();
    ro.width = 800, ro.height = 300, ro.cols = 5, ro.captions = captions, ro.n_captions = 5;
    ro.view[0] = 0.4, ro.view[1] = 0.1, ro.view[2] = 1; /* three-quarter view */
    tutorial_path(path, sizeof path, out, "02_mean_shape.png");
    TRY(ctx, tutorial_picture(ctx, path, items, 5, &ro));

    for (int i = 0; i < 4; i++)
        elsa_mesh_free(&faces[i]);
    elsa_mesh_free(&m);
    elsa_embed_plan_free(&emb);
    elsa_stats_examples_free(&examples);
    free(Xavg);
    free(Xref);
    elsa_stats_mean_free(&mean);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return 0;
}
