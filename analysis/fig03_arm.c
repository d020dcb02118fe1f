/* fig03_arm: the paper's Fig. 3 -- a synthetic arm (elsa synth arm, V ~
 * 2500) straight, bent 90 degrees at the elbow by linear blend skinning
 * (the joint collapses) and by a length-preserving arc bend; then in-betweens
 * from straight to the arc bend by edge-length interpolation (every frame
 * embedded, lib/interp) against vertex interpolation of the aligned poses.
 *
 * usage: fig03_arm OUTDIR
 *
 * Writes into OUTDIR:
 *   fig03_poses.png        straight, LBS, arc bend coloured by the relative
 *                          edge-length change against straight
 *   fig03_elbow.png        close-up of the elbow: LBS against the arc bend
 *   fig03_inbetweens.png   edge-length (top) vs vertex (bottom) in-betweens,
 *                          t = 0, 0.25, .., 1, coloured by the relative
 *                          edge-length error against the frame's targets
 *   fig03_path.csv         frame,t,volume_lengths,volume_vertex,max_rel_lengths,
 *                          max_rel_vertex,rms_rel_lengths,rms_rel_vertex,
 *                          closure_lengths,seconds_lengths
 *   fig03_volume.png, fig03_max_rel.png   the path's volume and max_rel
 *   fig03_summary.md
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

#define FRAMES 21
#define SHOWN 5

/* The faces of m whose three vertices lie within |x| < half of the elbow in
 * the straight pose Xs (the same faces for every pose), as a new mesh with
 * all of m's vertices (vertices compacted). */
static elsa_mesh *elbow(const elsa_mesh *m, const double *Xs, double half)
{
    int32_t *map = malloc(sizeof(int32_t) * (size_t)m->V), nv = 0, nf = 0;
    for (int32_t v = 0; v < m->V; v++)
        map[v] = -1;
    for (int32_t q = 0; q < m->F; q++) {
        const int32_t *c = m->faces + 3 * q;
        if (fabs(Xs[3 * c[0]]) < half && fabs(Xs[3 * c[1]]) < half && fabs(Xs[3 * c[2]]) < half) {
            nf++;
            for (int k = 0; k < 3; k++)
                if (map[c[k]] < 0)
                    map[c[k]] = nv++;
        }
    }
    elsa_mesh *out = NULL;
    if (elsa_mesh_alloc(NULL, nv, nf, &out)) {
        free(map);
        return NULL;
    }
    for (int32_t v = 0; v < m->V; v++)
        if (map[v] >= 0)
            memcpy(out->X + 3 * map[v], m->X + 3 * v, sizeof(double) * 3);
    nf = 0;
    for (int32_t q = 0; q < m->F; q++) {
        const int32_t *c = m->faces + 3 * q;
        if (fabs(Xs[3 * c[0]]) < half && fabs(Xs[3 * c[1]]) < half && fabs(Xs[3 * c[2]]) < half) {
            for (int k = 0; k < 3; k++)
                out->faces[3 * nf + k] = map[c[k]];
            nf++;
        }
    }
    free(map);
    return out;
}

/* rel[e] = |l_e - L_e| / L_e of positions X against L. */
static void rel_error(const elsa_topology *t, const double *X, const double *L, double *l,
                      double *rel)
{
    elsa_mesh_edge_lengths(t, X, l);
    for (int32_t e = 0; e < t->E; e++)
        rel[e] = fabs(l[e] - L[e]) / L[e];
}

static const char about[] =
    "The paper's Fig. 3: a synthetic arm bent by linear blend skinning and by a\n"
    "length-preserving arc bend, and in-betweens by edge lengths against vertex\n"
    "positions. Writes fig03_*.png, fig03_path.csv and fig03_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "fig03_arm", about, argc, argv);
    if (code)
        return code;
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.vertices = 2500;
    so.angle = 90;
    elsa_synth_set *set = NULL;
    elsa_mesh *pose[3] = {NULL, NULL, NULL};
    elsa_topology *t = NULL;
    if (elsa_synth_arm(f.ctx, &so, &set))
        return fig_done(&f, fig_fail(&f, "arm"));
    for (int k = 0; k < 3; k++)
        if (elsa_synth_set_mesh(f.ctx, set, k, &pose[k]))
            return fig_done(&f, fig_fail(&f, "arm"));
    if (elsa_topology_alloc(f.ctx, pose[0]->V, pose[0]->F, pose[0]->faces, &t))
        return fig_done(&f, fig_fail(&f, "topology"));
    const int32_t V = t->V, E = t->E, F = t->F;
    const size_t V3 = 3 * (size_t)V;
    double *L0 = malloc(sizeof(double) * E), *l = malloc(sizeof(double) * E),
           *rel = malloc(sizeof(double) * E);
    double *face_pose[3], vol_pose[3], max_change[3], mean_change[3];
    elsa_mesh_edge_lengths(t, pose[0]->X, L0);
    for (int k = 0; k < 3; k++) {
        face_pose[k] = malloc(sizeof(double) * F);
        rel_error(t, pose[k]->X, L0, l, rel);
        max_change[k] = 0;
        mean_change[k] = 0;
        for (int32_t e = 0; e < E; e++) {
            max_change[k] = fmax(max_change[k], rel[e]);
            mean_change[k] += rel[e] / E;
        }
        elsa_render_edge_to_face(t, rel, face_pose[k]);
        vol_pose[k] = elsa_mesh_volume(t, pose[k]->X);
    }
    printf("arm: V %d E %d F %d; volume straight %.4f, LBS %.4f, bend %.4f; largest relative "
           "edge change: LBS %.3f, bend %.3f (bound %.3f)\n", V, E, F, vol_pose[0], vol_pose[1],
           vol_pose[2], max_change[1], max_change[2], elsa_synth_arm_bound(set));

    /* in-betweens straight -> arc bend, edge-length and vertex */
    elsa_interp_path *path = NULL;
    const double *Xin[2] = {pose[0]->X, pose[2]->X};
    if (elsa_interp_path_linear(f.ctx, FRAMES, 0, 1, &path))
        return fig_done(&f, fig_fail(&f, "path"));
    elsa_interp_frame rep[2][FRAMES];
    elsa_mesh *shown[2][SHOWN];
    double *face_err[2][SHOWN];
    double *X = malloc(sizeof(double) * V3), *L = malloc(sizeof(double) * E);
    double seconds[2] = {0, 0};
    for (int mode = 0; mode < 2; mode++) {
        elsa_interp_options o = elsa_interp_options_default();
        o.mode = mode ? ELSA_INTERP_VERTEX : ELSA_INTERP_EMBED;
        elsa_interp *s = NULL;
        double t0 = elsa_now();
        if (elsa_interp_alloc(f.ctx, t, 2, Xin, &o, &s) || elsa_interp_start(f.ctx, s, path))
            return fig_done(&f, fig_fail(&f, "interp"));
        for (int i = 0; i < FRAMES; i++) {
            if (elsa_interp_next(f.ctx, s, X, L, &rep[mode][i]))
                return fig_done(&f, fig_fail(&f, "frame"));
            if (i % ((FRAMES - 1) / (SHOWN - 1)) == 0) {
                int j = i / ((FRAMES - 1) / (SHOWN - 1));
                shown[mode][j] = fig_mesh(t, X);
                face_err[mode][j] = malloc(sizeof(double) * F);
                rel_error(t, X, L, l, rel);
                elsa_render_edge_to_face(t, rel, face_err[mode][j]);
            }
        }
        seconds[mode] = elsa_now() - t0;
        elsa_interp_free(&s);
    }
    FILE *csv = fig_open(&f, "fig03_path.csv");
    if (!csv)
        return fig_done(&f, 4);
    fprintf(csv, "frame,t,volume_lengths,volume_vertex,max_rel_lengths,max_rel_vertex,"
                 "rms_rel_lengths,rms_rel_vertex,closure_lengths,seconds_lengths\n");
    double worst[2] = {0, 0}, vmin[2] = {INFINITY, INFINITY}, rmsw[2] = {0, 0};
    for (int i = 0; i < FRAMES; i++) {
        fprintf(csv, "%d,%.4f,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4f\n", i,
                (double)i / (FRAMES - 1), rep[0][i].volume, rep[1][i].volume,
                rep[0][i].max_rel, rep[1][i].max_rel, rep[0][i].rms_rel, rep[1][i].rms_rel,
                rep[0][i].closure_energy, rep[0][i].seconds);
        for (int m = 0; m < 2; m++) {
            worst[m] = fmax(worst[m], rep[m][i].max_rel);
            rmsw[m] = fmax(rmsw[m], rep[m][i].rms_rel);
            vmin[m] = fmin(vmin[m], rep[m][i].volume);
        }
    }
    fclose(csv);
    const int mid = FRAMES / 2;
    printf("path (%d frames): edge-length max_rel <= %.3g, volume >= %.4f (mid %.4f), %.2f s; "
           "vertex max_rel <= %.3g, volume >= %.4f (mid %.4f)\n", FRAMES, worst[0], vmin[0],
           rep[0][mid].volume, seconds[0], worst[1], vmin[1], rep[1][mid].volume);

    /* figures */
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = 3;
    ro.panel_width = 380;
    ro.panel_height = 300;
    ro.colorbar = 1;
    ro.colorbar_label = "|l - l0| / l0";
    ro.range_lo = 0;
    ro.range_hi = 0.25; /* the LBS joint reaches 0.9: clipped */
    char cap[3][96];
    const char *caps[3] = {cap[0], cap[1], cap[2]};
    snprintf(cap[0], sizeof cap[0], "straight  vol %.3f", vol_pose[0]);
    snprintf(cap[1], sizeof cap[1], "LBS 90deg  vol %.3f  max %.2f", vol_pose[1],
             max_change[1]);
    snprintf(cap[2], sizeof cap[2], "arc bend  vol %.3f  max %.2f", vol_pose[2],
             max_change[2]);
    ro.captions = caps;
    ro.n_captions = 3;
    elsa_render_item items[2 * SHOWN];
    for (int k = 0; k < 3; k++) {
        items[k] = fig_item(pose[k], k, 0);
        items[k].scalar = face_pose[k];
        items[k].scalar_kind = ELSA_RENDER_SCALAR_FACE;
    }
    int png[5] = {0};
    if (fig_sheet(&f, "fig03_poses.png", items, 3, &ro, &png[0]))
        return fig_done(&f, fig_fail(&f, "poses sheet"));
    /* the elbow, close up */
    elsa_mesh *el[2] = {elbow(pose[1], pose[0]->X, 1.6), elbow(pose[2], pose[0]->X, 1.6)};
    if (!el[0] || !el[1])
        return fig_done(&f, 4);
    {
        elsa_render_item ei[2] = {fig_item(el[0], 0, 1), fig_item(el[1], 1, 2)};
        const char *ecaps[2] = {"LBS: the joint collapses", "arc bend: rigid sections"};
        elsa_render_options eo = elsa_render_options_default();
        eo.cols = 2;
        eo.panel_width = eo.panel_height = 360;
        eo.view[0] = 0.45;
        eo.view[1] = -0.35;
        eo.view[2] = 1;
        eo.fit = ELSA_RENDER_FIT_PANEL;
        eo.captions = ecaps;
        eo.n_captions = 2;
        if (fig_sheet(&f, "fig03_elbow.png", ei, 2, &eo, &png[4]))
            return fig_done(&f, fig_fail(&f, "elbow sheet"));
    }
    elsa_mesh_free(&el[0]);
    elsa_mesh_free(&el[1]);
    double emax = 0;
    for (int m = 0; m < 2; m++)
        for (int j = 0; j < SHOWN; j++) {
            items[m * SHOWN + j] = fig_item(shown[m][j], m * SHOWN + j, 0);
            items[m * SHOWN + j].scalar = face_err[m][j];
            items[m * SHOWN + j].scalar_kind = ELSA_RENDER_SCALAR_FACE;
            for (int32_t q = 0; q < F; q++)
                emax = fmax(emax, face_err[m][j][q]);
        }
    char cap2[2 * SHOWN][96];
    const char *caps2[2 * SHOWN];
    for (int m = 0; m < 2; m++)
        for (int j = 0; j < SHOWN; j++) {
            int i = j * ((FRAMES - 1) / (SHOWN - 1));
            snprintf(cap2[m * SHOWN + j], sizeof cap2[0], "%s t=%.2f vol %.3f",
                     m ? "vertex" : "edge", (double)i / (FRAMES - 1), rep[m][i].volume);
            caps2[m * SHOWN + j] = cap2[m * SHOWN + j];
        }
    ro.cols = SHOWN;
    ro.rows = 2;
    ro.panel_width = 300;
    ro.panel_height = 170;
    ro.captions = caps2;
    ro.n_captions = 2 * SHOWN;
    ro.range_hi = emax;
    ro.colorbar_label = "|l - L| / L";
    if (fig_sheet(&f, "fig03_inbetweens.png", items, 2 * SHOWN, &ro, &png[1]))
        return fig_done(&f, fig_fail(&f, "in-betweens sheet"));
    elsa_plot_options po = elsa_plot_options_default();
    po.x = "t";
    po.y = "volume_lengths,volume_vertex";
    po.title = "arm straight -> arc bend: enclosed volume";
    po.ylabel = "volume";
    po.width = 700;
    po.height = 450;
    if (fig_plot(&f, elsa_plot_lines, "fig03_path.csv", "fig03_volume.png", &po, &png[2]))
        return fig_done(&f, fig_fail(&f, "volume plot"));
    po.y = "max_rel_lengths,max_rel_vertex";
    po.title = "arm straight -> arc bend: max relative edge-length error";
    po.ylabel = "max_rel";
    po.logy = 1;
    if (fig_plot(&f, elsa_plot_lines, "fig03_path.csv", "fig03_max_rel.png", &po, &png[3]))
        return fig_done(&f, fig_fail(&f, "max_rel plot"));

    FILE *md = fig_open(&f, "fig03_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Fig. 3: the arm -- LBS bend, length-preserving bend, in-betweens\n\n"
                "`elsa synth arm` (V %d, E %d): a capped cylinder (radius 0.5, length 10) "
                "straight, bent 90 degrees at the elbow by linear blend skinning, and by an arc "
                "bend of the axis that keeps every cross-section rigid.\n\n", V, E);
    if (png[0])
        fprintf(md, "![poses](fig03_poses.png)\n\n");
    if (png[4])
        fprintf(md, "Close-up of the elbow (faces within |x| < 1.6 of the straight pose):\n\n"
                    "![elbow](fig03_elbow.png)\n\n");
    fprintf(md, "| pose | volume | largest relative edge change vs straight | mean |\n"
                "|---|---|---|---|\n");
    const char *pn[3] = {"straight", "LBS", "arc bend"};
    for (int k = 0; k < 3; k++)
        fprintf(md, "| %s | %.4f | %.4f | %.4f |\n", pn[k], vol_pose[k], max_change[k],
                mean_change[k]);
    fprintf(md, "\nLBS loses %.1f%% of the volume (the joint collapses); the arc bend keeps "
                "%.2f%% (its length change is bounded by %.3f).\n\n",
            100 * (1 - vol_pose[1] / vol_pose[0]), 100 * vol_pose[2] / vol_pose[0],
            elsa_synth_arm_bound(set));
    fprintf(md, "## In-betweens straight -> arc bend (%d frames)\n\n", FRAMES);
    if (png[1])
        fprintf(md, "![in-betweens](fig03_inbetweens.png)\n\n");
    fprintf(md, "Top: edge-length interpolation, every frame embedded (one embedder, warm "
                "start); bottom: linear interpolation of the aligned vertex positions. Colour: "
                "relative edge-length error against the frame's interpolated lengths.\n\n");
    if (png[2])
        fprintf(md, "![volume](fig03_volume.png)\n\n");
    if (png[3])
        fprintf(md, "![max_rel](fig03_max_rel.png)\n\n");
    fprintf(md, "| method | max_rel (worst frame) | rms_rel (worst) | volume at t = 0.5 | "
                "smallest volume | time (s) |\n|---|---|---|---|---|---|\n"
                "| edge lengths | %.3g | %.3g | %.4f | %.4f | %.2f |\n"
                "| vertex | %.3g | %.3g | %.4f | %.4f | %.2f |\n\n",
            worst[0], rmsw[0], rep[0][mid].volume, vmin[0], seconds[0], worst[1], rmsw[1],
            rep[1][mid].volume, vmin[1], seconds[1]);
    fprintf(md, "The paper shows this experiment as pictures only (no numbers). Per-frame "
                "values: `fig03_path.csv`.\n");
    fclose(md);
    printf("fig03_arm: %.1f s\n", fig_elapsed(&f));
    for (int m = 0; m < 2; m++)
        for (int j = 0; j < SHOWN; j++) {
            elsa_mesh_free(&shown[m][j]);
            free(face_err[m][j]);
        }
    for (int k = 0; k < 3; k++) {
        elsa_mesh_free(&pose[k]);
        free(face_pose[k]);
    }
    free(X);
    free(L);
    free(L0);
    free(l);
    free(rel);
    elsa_interp_path_free(&path);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    return fig_done(&f, 0);
}
