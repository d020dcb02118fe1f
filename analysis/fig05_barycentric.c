/* fig05_barycentric: the paper's Fig. 5 -- barycentric interpolation of three
 * poses along a closed spline: a uniform Catmull-Rom spline in barycentric
 * coordinates through the three corners (1,0,0), (0,1,0), (0,0,1), so frames
 * 0, n/3 and 2n/3 are the inputs themselves.  Poses: Sumner's horse
 * (../shared/data/horse-poses: horse-01 gallop, horse-08 trot with the head
 * up, horse-09 head down), else three hand gestures (0, 6, 2), else the
 * synthetic bent ellipsoid (with a note).  Every frame embedded (lib/interp),
 * from its own combined angles (cold; FIG_WARM=predict for warm starts: the
 * same pictures on the horse, slower).
 *
 * usage: fig05_barycentric OUTDIR
 *
 * Writes into OUTDIR:
 *   fig05_barycentric.png  the loop's frames, one camera (inputs marked)
 *   fig05_weights.png      the three weights along the loop (gnuplot)
 *   fig05_frames.csv       frame,wA,wB,wC,closure_energy,rms_rel,max_rel,
 *                          rms_rel_edge,flips,iterations,seconds
 *   fig05_summary.md
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

#define K 3
#define FRAMES 9
#define COLS 3

static const char about[] =
    "The paper's Fig. 5: barycentric interpolation of three poses (horse, else\n"
    "hands, else synthetic) along a closed spline (FIG_WARM=predict: warm starts).\n"
    "Writes fig05_barycentric.png, fig05_weights.png, fig05_frames.csv, summary.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "fig05_barycentric", about, argc, argv);
    if (code)
        return code;
    const char *horse[K] = {"horse-poses/horse-01.obj", "horse-poses/horse-08.obj",
                            "horse-poses/horse-09.obj"};
    const char *hand[K] = {"hand-gestures/0.off", "hand-gestures/6.off", "hand-gestures/2.off"};
    const char *const *use = NULL;
    char src[160], path[4096];
    elsa_mesh *in[K] = {NULL};
    elsa_synth_set *set = NULL;
    double view[3] = {0, 0, 1}, up[3] = {0, 1, 0};
    if (fig_data(path, sizeof path, horse[0])) {
        use = horse;
        snprintf(src, sizeof src, "Sumner's horse: horse-01, horse-08, horse-09");
        elsa_render_view_parse("left", view, up);
    } else if (fig_data(path, sizeof path, hand[0])) {
        use = hand;
        snprintf(src, sizeof src, "hand gestures 0, 6, 2 (horse-poses absent)");
        printf("fig05_barycentric: horse-poses absent: using hand gestures\n");
    }
    if (use) {
        for (int k = 0; k < K; k++) {
            fig_data(path, sizeof path, use[k]);
            if (elsa_mesh_read(f.ctx, path, NULL, &in[k], NULL))
                return fig_done(&f, fig_fail(&f, path));
        }
    } else {
        printf("fig05_barycentric: no horse-poses or hand-gestures in the data folder (set "
               "ELSA_DATA): using the synthetic bent ellipsoid\n");
        elsa_synth_shape_options so = elsa_synth_shape_options_default();
        so.vertices = 2562;
        so.steps = K;
        so.angle = 120;
        if (elsa_synth_bend(f.ctx, &so, &set))
            return fig_done(&f, fig_fail(&f, "bend"));
        for (int k = 0; k < K; k++)
            if (elsa_synth_set_mesh(f.ctx, set, k, &in[k]))
                return fig_done(&f, fig_fail(&f, "bend"));
        snprintf(src, sizeof src, "synthetic bent ellipsoid, 0, 60, 120 degrees");
    }
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(f.ctx, in[0]->V, in[0]->F, in[0]->faces, &t))
        return fig_done(&f, fig_fail(&f, "topology"));
    const double *X[K] = {in[0]->X, in[1]->X, in[2]->X};
    const double P[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    elsa_interp_path *p = NULL;
    elsa_interp *s = NULL;
    elsa_interp_options o = elsa_interp_options_default();
    /* the spline overshoots (weights down to -0.12): a few faces of the
     * extrapolated lengths leave the triangle inequalities; clamp them */
    o.clamp = 1;
    const char *warm_name = NULL;
    o.warm = fig_warm(ELSA_WARM_NONE, &warm_name); /* cold: as good here, and faster */
    if (elsa_interp_path_spline(f.ctx, FRAMES, 3, P, &p) ||
        elsa_interp_alloc(f.ctx, t, K, X, &o, &s) || elsa_interp_start(f.ctx, s, p))
        return fig_done(&f, fig_fail(&f, "interp"));
    elsa_mesh *frame[FRAMES] = {NULL};
    elsa_interp_frame rep[FRAMES];
    double *Xf = malloc(sizeof(double) * 3 * (size_t)t->V);
    FILE *csv = fig_open(&f, "fig05_frames.csv");
    if (!csv || !Xf)
        return fig_done(&f, 4);
    fprintf(csv, "frame,wA,wB,wC,closure_energy,rms_rel,max_rel,rms_rel_edge,flips,"
                 "clamped_faces,iterations,seconds\n");
    double worst = 0, worst_rms = 0, secs = 0, wmin = 0;
    int clamped = 0;
    for (int i = 0; i < FRAMES; i++) {
        if (elsa_interp_next(f.ctx, s, Xf, NULL, &rep[i]))
            return fig_done(&f, fig_fail(&f, "frame"));
        frame[i] = fig_mesh(t, Xf);
        const double *w = p->w + K * i;
        fprintf(csv, "%d,%.5f,%.5f,%.5f,%.6g,%.6g,%.6g,%.6g,%d,%d,%d,%.4f\n", i, w[0], w[1],
                w[2], rep[i].closure_energy, rep[i].rms_rel, rep[i].max_rel,
                rep[i].rms_rel_edge, rep[i].flipped, rep[i].clamped_faces, rep[i].iterations,
                rep[i].seconds);
        clamped += rep[i].clamped_faces;
        for (int k = 0; k < K; k++)
            wmin = fmin(wmin, w[k]);
        worst = fmax(worst, rep[i].max_rel);
        worst_rms = fmax(worst_rms, rep[i].rms_rel);
        secs += rep[i].seconds;
        printf("frame %2d (%.2f %.2f %.2f): closure %.3g max_rel %.3g rms_rel %.3g flips %d "
               "%.2f s\n", i, w[0], w[1], w[2], rep[i].closure_energy, rep[i].max_rel,
               rep[i].rms_rel, rep[i].flipped, rep[i].seconds);
    }
    fclose(csv);
    elsa_render_item items[FRAMES];
    char capbuf[FRAMES][64];
    const char *caps[FRAMES];
    for (int i = 0; i < FRAMES; i++) {
        const double *w = p->w + K * i;
        int input = i % (FRAMES / K) == 0 ? i / (FRAMES / K) : -1;
        items[i] = fig_item(frame[i], i, input >= 0 ? 1 + input : 0);
        if (input >= 0)
            snprintf(capbuf[i], sizeof capbuf[0], "%d: input %c", i, 'A' + input);
        else
            snprintf(capbuf[i], sizeof capbuf[0], "%d: %.2f %.2f %.2f", i, w[0], w[1], w[2]);
        caps[i] = capbuf[i];
    }
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = COLS;
    ro.rows = FRAMES / COLS;
    ro.panel_width = 330;
    ro.panel_height = 230;
    memcpy(ro.view, view, sizeof view);
    memcpy(ro.up, up, sizeof up);
    ro.captions = caps;
    ro.n_captions = FRAMES;
    int png[2] = {0, 0};
    if (fig_sheet(&f, "fig05_barycentric.png", items, FRAMES, &ro, &png[0]))
        return fig_done(&f, fig_fail(&f, "contact sheet"));
    elsa_plot_options po = elsa_plot_options_default();
    po.x = "frame";
    po.y = "wA,wB,wC";
    po.title = "barycentric weights along the closed Catmull-Rom spline";
    po.ylabel = "weight";
    po.width = 700;
    po.height = 400;
    if (fig_plot(&f, elsa_plot_lines, "fig05_frames.csv", "fig05_weights.png", &po, &png[1]))
        return fig_done(&f, fig_fail(&f, "weights plot"));
    FILE *md = fig_open(&f, "fig05_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Fig. 5: barycentric interpolation of three poses along a spline\n\n"
                "Inputs: %s (V %d, E %d). A closed uniform Catmull-Rom spline through the "
                "barycentric corners A, B, C; %d frames, frames 0, %d, %d are the inputs. The "
                "spline overshoots between the corners (smallest weight %.3f: a mild "
                "extrapolation; %d faces of the targets left the triangle inequalities and "
                "were clamped, `interp/clamp.h`). Every frame embedded (`elsa_interp`, warm start: "
                "%s; aligned to the previous frame).\n\n",
            src, t->V, t->E, FRAMES, FRAMES / 3, 2 * FRAMES / 3, wmin, clamped, warm_name);
    if (png[0])
        fprintf(md, "![fig05](fig05_barycentric.png)\n\nInputs in colour, in-betweens in "
                    "blue; one camera.\n\n");
    if (png[1])
        fprintf(md, "![weights](fig05_weights.png)\n\n");
    fprintf(md, "| frame | wA | wB | wC | closure energy | max_rel | rms_rel | flips | clamped "
                "| time (s) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < FRAMES; i++) {
        const double *w = p->w + K * i;
        fprintf(md, "| %d | %.3f | %.3f | %.3f | %.3g | %.3g | %.3g | %d | %d | %.2f |\n", i,
                w[0], w[1], w[2], rep[i].closure_energy, rep[i].max_rel, rep[i].rms_rel,
                rep[i].flipped, rep[i].clamped_faces, rep[i].seconds);
    }
    fprintf(md, "\nWorst frame: max_rel %.3g, rms_rel %.3g; %.1f s for %d frames (+ %.2f s "
                "analysis). The paper gives no numbers for this figure.\n",
            worst, worst_rms, secs, FRAMES, elsa_interp_seconds_analysis(s));
    fclose(md);
    printf("fig05_barycentric: worst max_rel %.3g rms_rel %.3g, %.1f s\n", worst, worst_rms,
           fig_elapsed(&f));
    for (int i = 0; i < FRAMES; i++)
        elsa_mesh_free(&frame[i]);
    for (int k = 0; k < K; k++)
        elsa_mesh_free(&in[k]);
    free(Xf);
    elsa_interp_free(&s);
    elsa_interp_path_free(&p);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    return fig_done(&f, 0);
}
