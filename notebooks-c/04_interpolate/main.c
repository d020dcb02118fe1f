/* Tutorial 04: in-betweens of two meshes by interpolating edge lengths,
 * against interpolating vertex positions.
 *
 *   tutorial_04 [OUTDIR]      (default .)
 *
 * Writes OUTDIR/04_interpolate.png. */
#include <math.h>

#include "tutorial.h"

#define FRAMES 5

int main(int argc, char **argv)
{
    const char *out = tutorial_out_dir(argc, argv);
    elsa_context *ctx = elsa_context_alloc();
    char path[4200];

    /* A straight arm and the same arm bent 150 degrees at the elbow, the
     * bend keeping every cross-section rigid (the paper's Fig. 3). */
    elsa_synth_shape_options ao = elsa_synth_shape_options_default();
    ao.vertices = 1200;
    ao.angle = 150;
    elsa_synth_set *arm = NULL;
    elsa_mesh *in[2] = {NULL, NULL};
    TRY(ctx, elsa_synth_arm(ctx, &ao, &arm));
    TRY(ctx, elsa_synth_set_mesh(ctx, arm, 0, &in[0])); /* straight */
    TRY(ctx, elsa_synth_set_mesh(ctx, arm, 2, &in[1])); /* bend */
    elsa_topology *t = NULL;
    TRY(ctx, elsa_topology_alloc(ctx, arm->V, arm->F, arm->faces, &t));
    printf("arm: V %d, E %d; %s -> %s, %d frames\n", t->V, t->E, arm->names[0], arm->names[2],
           FRAMES);

    /* The same path, t = 0 .. 1, in both modes.  Each frame's targets are
     * L(t) = (1 - t) L_straight + t L_bend; the errors measure how far the
     * frame's own lengths are from them. */
    const double *X[2] = {in[0]->X, in[1]->X};
    elsa_interp_path *path01 = NULL;
    TRY(ctx, elsa_interp_path_linear(ctx, FRAMES, 0.0, 1.0, &path01));
    elsa_mesh *frames[2][FRAMES];
    double *err[2][FRAMES]; /* per face: mean relative length error of its sides */
    double *L = malloc(sizeof(double) * (size_t)t->E), *l = malloc(sizeof(double) * (size_t)t->E);
    elsa_render_item items[2 * FRAMES];
    char captions[2 * FRAMES][32];
    const char *caption_ptr[2 * FRAMES];
    const char *mode_name[2] = {"lengths", "vertices"};
    for (int mode = 0; mode < 2; mode++) {
        elsa_interp_options io = elsa_interp_options_default();
        io.mode = mode == 0 ? ELSA_INTERP_EMBED : ELSA_INTERP_VERTEX;
        elsa_interp *seq = NULL;
        TRY(ctx, elsa_interp_alloc(ctx, t, 2, X, &io, &seq));
        TRY(ctx, elsa_interp_start(ctx, seq, path01));
        printf("%s:\n", mode_name[mode]);
        for (int i = 0; i < FRAMES; i++) {
            elsa_interp_frame fr;
            TRY(ctx, elsa_mesh_copy(ctx, in[0], &frames[mode][i]));
            TRY(ctx, elsa_interp_next(ctx, seq, frames[mode][i]->X, L, &fr));
            elsa_mesh_edge_lengths(t, frames[mode][i]->X, l);
            for (int32_t e = 0; e < t->E; e++)
                l[e] = fabs(l[e] - L[e]) / L[e];
            err[mode][i] = malloc(sizeof(double) * (size_t)t->F);
            elsa_render_edge_to_face(t, l, err[mode][i]);
            printf("  t = %.2f: rms_rel %.1e  max_rel %.1e  volume %.3f  %.3f s\n",
                   path01->w[2 * i + 1], fr.rms_rel, fr.max_rel, fr.volume, fr.seconds);
            int p = mode * FRAMES + i;
            snprintf(captions[p], sizeof captions[p], "%s t=%.2f", mode_name[mode],
                     path01->w[2 * i + 1]);
            caption_ptr[p] = captions[p];
            items[p] = (elsa_render_item){.mesh = frames[mode][i], .panel = p,
                                          .scalar = err[mode][i],
                                          .scalar_kind = ELSA_RENDER_SCALAR_FACE};
        }
        elsa_interp_free(&seq);
    }

    /* Top row edge lengths, bottom row vertices, one camera for all,
     * coloured by the relative length error |l - L(t)| / L(t). */
    elsa_render_options ro = elsa_render_options_default();
    ro.width = 800, ro.height = 300, ro.cols = FRAMES, ro.rows = 2;
    ro.colorbar = 1, ro.colorbar_label = "|l-L|/L", ro.range_lo = 0, ro.range_hi = 0.2;
    ro.captions = caption_ptr, ro.n_captions = 2 * FRAMES;
    tutorial_path(path, sizeof path, out, "04_interpolate.png");
    TRY(ctx, tutorial_picture(ctx, path, items, 2 * FRAMES, &ro));

    for (int mode = 0; mode < 2; mode++)
        for (int i = 0; i < FRAMES; i++)
            elsa_mesh_free(&frames[mode][i]), free(err[mode][i]);
    free(L), free(l);
    elsa_interp_path_free(&path01);
    elsa_topology_free(&t);
    elsa_mesh_free(&in[0]);
    elsa_mesh_free(&in[1]);
    elsa_synth_set_free(&arm);
    elsa_context_free(&ctx);
    return 0;
}
