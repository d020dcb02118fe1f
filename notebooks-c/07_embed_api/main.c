/* Tutorial 07: the embedder in detail -- options, the result struct, one
 * embedder reused for many targets, and errors.
 *
 *   tutorial_07 [OUTDIR]      (default .)
 *
 * Writes OUTDIR/07_embed_api.png. */
#include <math.h>

#include "tutorial.h"

static void print_result(const char *what, const elsa_embed_result *r)
{
    printf("%s:\n"
           "  dihedral: %s after %d steps (stop: %s), closure energy %.2e -> %.2e\n"
           "  lengths:  rms_rel %.2e, max_rel %.2e (edge %d), rms_rel_edge %.2e%s\n"
           "  folded faces %d, RMS distance to the reference %.4f\n"
           "  seconds:  dihedral %.3f, frames %.3f, positions %.3f, polish %.3f, total %.3f\n",
           what, r->converged ? "converged" : "NOT converged", r->dihedral.iterations,
           elsa_embed_stop_reason_name(r->dihedral.stop), r->dihedral.energy_initial,
           r->closure_energy, r->rms_rel, r->max_rel, r->max_rel_edge, r->rms_rel_edge,
           r->polished ? " (polished)" : "", r->flipped, r->align_rms, r->seconds_dihedral,
           r->seconds_frames, r->seconds_positions, r->seconds_polish, r->seconds_total);
}

/* Per-face mean of the relative length errors |l - L| / L of positions X. */
static double *face_errors(const elsa_topology *t, const double *X, const double *L)
{
    double *l = malloc(sizeof(double) * (size_t)t->E), *face = malloc(sizeof(double) * (size_t)t->F);
    elsa_mesh_edge_lengths(t, X, l);
    for (int32_t e = 0; e < t->E; e++)
        l[e] = fabs(l[e] - L[e]) / L[e];
    elsa_render_edge_to_face(t, l, face);
    free(l);
    return face;
}

int main(int argc, char **argv)
{
    const char *out = tutorial_out_dir(argc, argv);
    elsa_context *ctx = elsa_context_alloc();
    char path[4200];

    /* Four faces in memory: two people, neutral and happy. */
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 2;
    fo.vertices = 1000;
    fo.expressions = 1u << ELSA_SYNTH_NEUTRAL | 1u << ELSA_SYNTH_HAPPY;
    elsa_synth_set *set = NULL;
    elsa_topology *t = NULL;
    elsa_mesh *ref = NULL, *happy = NULL, *m[3];
    TRY(ctx, elsa_synth_faces(ctx, &fo, &set));
    TRY(ctx, elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t));
    TRY(ctx, elsa_synth_set_mesh(ctx, set, 0, &ref));   /* s0000_neutral: the guess */
    TRY(ctx, elsa_synth_set_mesh(ctx, set, 1, &happy)); /* s0000_happy: a target */
    size_t E = (size_t)t->E;
    double *L = malloc(sizeof(double) * E), *Ln = malloc(sizeof(double) * E);
    double *Ls = malloc(sizeof(double) * E), *Xs = malloc(sizeof(double) * 3 * (size_t)t->V);
    elsa_mesh_edge_lengths(t, happy->X, L);

    /* 1. Options: a struct with documented defaults; change what you need. */
    elsa_embed_options o = elsa_embed_options_default();
    printf("defaults: Gauss-Newton %d steps at most, energy tol %.0e, stall below %.0f%% "
           "over %d steps, initial damping %.0e, polish when max_rel > %.0e, align %d, "
           "check lengths %d\n", o.dihedral.max_iterations, o.dihedral.energy_tol,
           100 * o.dihedral.stall_tol, o.dihedral.stall_window, o.dihedral.initial_damping,
           o.polish_threshold, o.align, o.check_lengths);
    o.polish_mode = ELSA_POLISH_OFF; /* to see what the closure solve alone gives */

    /* 2. One embedder per topology: the analysis is paid once. */
    elsa_embed_plan *emb = NULL;
    elsa_embed_result r;
    TRY(ctx, elsa_embed_plan_alloc(ctx, t, &o, &emb));
    for (int i = 0; i < 3; i++)
        TRY(ctx, elsa_mesh_copy(ctx, ref, &m[i]));

    /* 3. A realisable target: the happy face's own lengths, in one jump
     * from the neutral face (beta NULL: the reference's bending angles).
     * Check the result: "converged" includes a stall (the energy falling
     * by less than stall_tol over stall_window steps), so look at
     * closure_energy and max_rel too. */
    TRY(ctx, elsa_embed_plan_embed(ctx, emb, L, NULL, ref->X, m[0]->X, &r));
    print_result("happy lengths from the neutral face", &r);
    printf("  analysis (once, at alloc): %.3f s\n", r.seconds_analysis);
    double rms;
    TRY(ctx, elsa_rigid_align(ctx, t->V, m[0]->X, happy->X, &rms));
    printf("  RMS distance to the true happy face: %.2e\n", rms);

    /* 4. The polish: Levenberg-Marquardt on the vertex positions against
     * the relative length error, after the closure solve.  The same
     * embedder, new options (AUTO, the default: when max_rel > polish_threshold). */
    o.polish_mode = ELSA_POLISH_AUTO;
    elsa_embed_plan_set_options(emb, &o);
    TRY(ctx, elsa_embed_plan_embed(ctx, emb, L, NULL, ref->X, m[1]->X, &r));
    print_result("the same, polished", &r);
    TRY(ctx, elsa_rigid_align(ctx, t->V, m[1]->X, happy->X, &rms));
    printf("  RMS distance to the true happy face: %.2e\n", rms);

    /* 5. A target no mesh has: every length off by ~0.3% at random.  The
     * closure energy cannot reach 0; the polish finds the best fit. */
    elsa_rng rng;
    elsa_rng_seed(&rng, 7);
    for (size_t e = 0; e < E; e++)
        Ln[e] = L[e] * (1 + 0.003 * elsa_rng_normal(&rng));
    TRY(ctx, elsa_embed_plan_embed(ctx, emb, Ln, NULL, ref->X, m[2]->X, &r));
    print_result("noisy lengths (0.3%), polished", &r);

    /* 6. Errors: a status code, and the reason in the context. */
    memcpy(Ls, L, sizeof(double) * E);
    Ls[t->face_edges[0]] = 10 * L[t->face_edges[0]]; /* one side longer than the others */
    int rc = elsa_embed_plan_embed(ctx, emb, Ls, NULL, ref->X, Xs, &r);
    printf("impossible triangle: status %d (%s): %s\n", rc, elsa_status_name(rc),
           elsa_context_message(ctx));
    elsa_context_clear(ctx);
    Ls[t->face_edges[0]] = NAN;
    rc = elsa_embed_plan_embed(ctx, emb, Ls, NULL, ref->X, Xs, &r);
    printf("NaN length:          status %d (%s): %s\n", rc, elsa_status_name(rc),
           elsa_context_message(ctx));
    elsa_context_clear(ctx);

    /* The relative length errors of the three embeddings, on one scale. */
    double *err[3] = {face_errors(t, m[0]->X, L), face_errors(t, m[1]->X, L),
                      face_errors(t, m[2]->X, Ln)};
    const char *captions[3] = {"no polish", "polished", "noisy, polished"};
    elsa_render_item items[3];
    for (int i = 0; i < 3; i++)
        items[i] = (elsa_render_item){.mesh = m[i], .panel = i, .scalar = err[i],
                                      .scalar_kind = ELSA_RENDER_SCALAR_FACE};
    elsa_render_options ro = elsa_render_options_default();
    ro.width = 800, ro.height = 300, ro.cols = 3, ro.captions = captions, ro.n_captions = 3;
    ro.view[0] = 0.4, ro.view[1] = 0.1, ro.view[2] = 1;
    ro.colorbar = 1, ro.colorbar_label = "|l-L|/L", ro.range_lo = 0, ro.range_hi = 0.005;
    tutorial_path(path, sizeof path, out, "07_embed_api.png");
    TRY(ctx, tutorial_picture(ctx, path, items, 3, &ro));

    for (int i = 0; i < 3; i++)
        elsa_mesh_free(&m[i]), free(err[i]);
    free(L), free(Ln), free(Ls), free(Xs);
    elsa_embed_plan_free(&emb);
    elsa_mesh_free(&ref);
    elsa_mesh_free(&happy);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
    return 0;
}
