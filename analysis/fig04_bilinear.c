/* fig04_bilinear: the paper's Fig. 4 -- bilinear interpolation of four hand
 * poses (../shared/data/hand-gestures: 6 open palm, 2 V sign, 13 flat hand
 * with the fingers together, 3 three fingers and the thumb out; FIG_HANDS=a,b,c,d
 * picks others) at the corners of the unit square,
 * along the circle inscribed in it: w = ((1-u)(1-v), u(1-v), (1-u)v, uv) at
 * (u, v) = (0.5, 0.5) + 0.5 (cos phi, sin phi).  Every frame is embedded
 * (lib/interp, one embedder, cold starts -- see below --, each frame aligned
 * to the previous one).
 * Without the data: four poses of the synthetic bent ellipsoid (elsa synth
 * bend, 2562 vertices), with a note.
 *
 * usage: fig04_bilinear OUTDIR
 *
 * Writes into OUTDIR:
 *   fig04_bilinear.png   the four corners (top row) and the 12 frames of the
 *                        loop, one camera
 *   fig04_frames.csv     frame,phi_deg,u,v,wA,wB,wC,wD,closure_energy,rms_rel,
 *                        max_rel,rms_rel_edge,flips,iterations,seconds
 *   fig04_summary.md
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

#define K 4
#define FRAMES 12
#define COLS 6

static const char about[] =
    "The paper's Fig. 4: bilinear interpolation of four hand poses along a circle\n"
    "(FIG_HANDS=a,b,c,d picks them; synthetic bends without the data). Writes\n"
    "fig04_bilinear.png, its CSV and fig04_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "fig04_bilinear", about, argc, argv);
    if (code)
        return code;
    const char *pick[K] = {"6", "2", "13", "3"};
    const char *what[K] = {"open", "V sign", "flat, closed", "three fingers"};
    char src[256] = "hand-gestures";
    elsa_mesh *in[K] = {NULL};
    elsa_synth_set *set = NULL;
    char path[4096];
    int real = fig_data(path, sizeof path, "hand-gestures/6.off");
    static char envpick[K][16];
    const char *env = getenv("FIG_HANDS");
    if (env && sscanf(env, "%15[^,],%15[^,],%15[^,],%15s", envpick[0], envpick[1], envpick[2],
                      envpick[3]) == 4)
        for (int k = 0; k < K; k++)
            pick[k] = envpick[k];
    if (real) {
        snprintf(src, sizeof src, "hand-gestures, poses %s, %s, %s, %s", pick[0], pick[1],
                 pick[2], pick[3]);
        if (env)
            for (int k = 0; k < K; k++)
                what[k] = pick[k];
        for (int k = 0; k < K; k++) {
            char sub[64];
            snprintf(sub, sizeof sub, "hand-gestures/%s.off", pick[k]);
            fig_data(path, sizeof path, sub);
            if (elsa_mesh_read(f.ctx, path, NULL, &in[k], NULL))
                return fig_done(&f, fig_fail(&f, path));
        }
    } else {
        printf("fig04_bilinear: %s absent (set ELSA_DATA): using the synthetic bent "
               "ellipsoid instead\n", path);
        elsa_synth_shape_options so = elsa_synth_shape_options_default();
        so.vertices = 2562;
        so.steps = K;
        so.angle = 120;
        if (elsa_synth_bend(f.ctx, &so, &set))
            return fig_done(&f, fig_fail(&f, "bend"));
        for (int k = 0; k < K; k++)
            if (elsa_synth_set_mesh(f.ctx, set, k, &in[k]))
                return fig_done(&f, fig_fail(&f, "bend"));
        snprintf(src, sizeof src, "synthetic bent ellipsoid (elsa synth bend, 0..120 deg)");
        static const char *bw[K] = {"0 deg", "40 deg", "80 deg", "120 deg"};
        static const char *bp[K] = {"bend000", "bend001", "bend002", "bend003"};
        for (int k = 0; k < K; k++) {
            what[k] = bw[k];
            pick[k] = bp[k];
        }
    }
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(f.ctx, in[0]->V, in[0]->F, in[0]->faces, &t))
        return fig_done(&f, fig_fail(&f, "topology"));
    const size_t V3 = 3 * (size_t)t->V;
    const double *X[K];
    for (int k = 0; k < K; k++)
        X[k] = in[k]->X;
    elsa_interp_path *p = NULL;
    elsa_interp *s = NULL;
    elsa_interp_options o = elsa_interp_options_default();
    /* Cold starts (every frame from its own combined input angles): with the
     * default PREDICT warm start a crumpled frame on this loop was carried
     * on round it (seen with poses 6, 2, 19, 15: frames 8-11 crumpled with
     * flips = 0; cold starts fixed frames 10-11, not 8-9).  The poses used
     * here embed cleanly from cold starts.  FIG_WARM=predict|anchored|previous
     * selects the others (figutil.h). */
    const char *warm_name = NULL;
    o.warm = fig_warm(ELSA_WARM_NONE, &warm_name);
    const double phase = -M_PI / 2; /* start at the bottom edge, between A and B */
    if (elsa_interp_path_bilinear(f.ctx, FRAMES, 0.5, 0.5, 0.5, phase, &p) ||
        elsa_interp_alloc(f.ctx, t, K, X, &o, &s) || elsa_interp_start(f.ctx, s, p))
        return fig_done(&f, fig_fail(&f, "interp"));
    elsa_mesh *frame[FRAMES] = {NULL}, *corner[K] = {NULL};
    elsa_interp_frame rep[FRAMES];
    double *Xf = malloc(sizeof(double) * V3);
    FILE *csv = fig_open(&f, "fig04_frames.csv");
    if (!csv || !Xf)
        return fig_done(&f, 4);
    fprintf(csv, "frame,phi_deg,u,v,wA,wB,wC,wD,closure_energy,rms_rel,max_rel,rms_rel_edge,"
                 "flips,iterations,seconds\n");
    double worst = 0, worst_rms = 0, secs = 0;
    int flips = 0;
    for (int i = 0; i < FRAMES; i++) {
        if (elsa_interp_next(f.ctx, s, Xf, NULL, &rep[i]))
            return fig_done(&f, fig_fail(&f, "frame"));
        frame[i] = fig_mesh(t, Xf);
        double phi = phase + 2 * M_PI * i / FRAMES;
        const double *w = p->w + K * i;
        fprintf(csv, "%d,%.1f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.6g,%.6g,%.6g,%.6g,%d,%d,%.4f\n",
                i, phi * 180 / M_PI, 0.5 + 0.5 * cos(phi), 0.5 + 0.5 * sin(phi), w[0], w[1],
                w[2], w[3], rep[i].closure_energy, rep[i].rms_rel, rep[i].max_rel,
                rep[i].rms_rel_edge, rep[i].flipped, rep[i].iterations, rep[i].seconds);
        worst = fmax(worst, rep[i].max_rel);
        worst_rms = fmax(worst_rms, rep[i].rms_rel);
        secs += rep[i].seconds;
        flips += rep[i].flipped > 0 ? rep[i].flipped : 0;
        printf("frame %2d (u %.2f, v %.2f): closure %.3g max_rel %.3g rms_rel %.3g flips %d "
               "%.2f s\n", i, 0.5 + 0.5 * cos(phi), 0.5 + 0.5 * sin(phi), rep[i].closure_energy,
               rep[i].max_rel, rep[i].rms_rel, rep[i].flipped, rep[i].seconds);
    }
    fclose(csv);
    /* corners as aligned by the interpolator (to input A), beside frame 0 */
    for (int k = 0; k < K; k++)
        corner[k] = fig_mesh(t, elsa_interp_input_aligned(s, k));
    elsa_render_item items[K + FRAMES];
    char capbuf[COLS * 3][64];
    const char *caps[COLS * 3];
    const char *cn[K] = {"A (0,0)", "B (1,0)", "C (0,1)", "D (1,1)"};
    for (int c = 0; c < COLS * 3; c++) {
        capbuf[c][0] = '\0';
        caps[c] = capbuf[c];
    }
    for (int k = 0; k < K; k++) {
        items[k] = fig_item(corner[k], k, 1 + k);
        snprintf(capbuf[k], sizeof capbuf[0], "%s: %s%s %s", cn[k], real ? "hand " : "",
                 real ? pick[k] : "", what[k]);
    }
    for (int i = 0; i < FRAMES; i++) {
        items[K + i] = fig_item(frame[i], COLS + i, 0);
        double phi = phase + 2 * M_PI * i / FRAMES;
        snprintf(capbuf[COLS + i], sizeof capbuf[0], "%d: u %.2f v %.2f", i,
                 0.5 + 0.5 * cos(phi), 0.5 + 0.5 * sin(phi));
    }
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = COLS;
    ro.rows = 3;
    ro.panel_width = 240;
    ro.panel_height = 260;
    ro.captions = caps;
    ro.n_captions = COLS * 3;
    int png = 0;
    if (fig_sheet(&f, "fig04_bilinear.png", items, K + FRAMES, &ro, &png))
        return fig_done(&f, fig_fail(&f, "contact sheet"));
    FILE *md = fig_open(&f, "fig04_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Fig. 4: bilinear interpolation of four poses\n\n"
                "Inputs: %s, V %d, E %d. Corners A (0,0) = %s, B (1,0) = %s, C (0,1) = %s, "
                "D (1,1) = %s. %d frames on the circle inscribed in the unit square, "
                "(u, v) = (0.5, 0.5) + 0.5 (cos phi, sin phi), phi from -90 degrees; every frame "
                "embedded (`elsa_interp`, warm start: %s, each frame aligned to the "
                "previous).\n\n",
            src, t->V, t->E, what[0], what[1], what[2], what[3], FRAMES, warm_name);
    if (png)
        fprintf(md, "![fig04](fig04_bilinear.png)\n\nTop row: the corners (aligned to A). "
                    "Rows 2-3: the loop, one camera for all panels.\n\n");
    fprintf(md, "| frame | u | v | closure energy | max_rel | rms_rel | flips | time (s) |\n"
                "|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < FRAMES; i++) {
        double phi = phase + 2 * M_PI * i / FRAMES;
        fprintf(md, "| %d | %.2f | %.2f | %.3g | %.3g | %.3g | %d | %.2f |\n", i,
                0.5 + 0.5 * cos(phi), 0.5 + 0.5 * sin(phi), rep[i].closure_energy,
                rep[i].max_rel, rep[i].rms_rel, rep[i].flipped, rep[i].seconds);
    }
    fprintf(md, "\nWhy cold starts and these poses: with poses 6, 2, 19, 15 and the default warm "
                "start (PREDICT), frames 8-11 came out crumpled (fingers folded, yet max_rel < "
                "3%% and no flipped face counted); from cold starts frames 10-11 were clean "
                "but 8-9 (between hands 19 and 6) stayed crumpled. So the warm start carries "
                "a crumpled frame on round the loop, and some in-betweens of very different "
                "hand poses have no clean embedding from either start. "
                "`FIG_HANDS=6,2,19,15 FIG_WARM=predict` reproduces it.\n");
    fprintf(md, "\nWorst frame: max_rel %.3g, rms_rel %.3g; %d flipped faces in all; "
                "%.1f s for %d frames (+ %.2f s analysis). The paper shows this figure "
                "without numbers; its Fig. 12 quotes rms_rel peaks of 0.75%% (the paper) and "
                "0.5%% (Winkler et al.) on its sequences.\n",
            worst, worst_rms, flips, secs, FRAMES, elsa_interp_seconds_analysis(s));
    fclose(md);
    printf("fig04_bilinear: worst max_rel %.3g rms_rel %.3g, %.1f s\n", worst, worst_rms,
           fig_elapsed(&f));
    for (int i = 0; i < FRAMES; i++)
        elsa_mesh_free(&frame[i]);
    for (int k = 0; k < K; k++) {
        elsa_mesh_free(&corner[k]);
        elsa_mesh_free(&in[k]);
    }
    free(Xf);
    elsa_interp_free(&s);
    elsa_interp_path_free(&p);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    return fig_done(&f, 0);
}
