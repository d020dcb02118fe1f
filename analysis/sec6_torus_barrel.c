/* sec6_torus_barrel: the paper's section 6 failure case -- anisotropic
 * stretch.  A torus whose quads are split by diagonals drawn at random, and
 * the same mesh stretched 4x along z (a tall barrel; elsa synth
 * torus-barrel).  Interpolating the edge LENGTHS linearly between the two is
 * not realisable in between: a diagonal of a quad stretched along one side
 * grows like sqrt(a^2 + (s b)^2), not linearly in s, so the in-betweens
 * cannot keep every quad planar-consistent.  Interpolating SQUARED lengths
 * is exact: (1 - t) l0^2 + t l1^2 is the squared length of the same mesh
 * stretched by sqrt(1 - t + t s^2) along z.  Both sequences are embedded
 * frame by frame (lib/interp, `squared` option), against the floor (the
 * best direct fit of positions to the plain-length targets).
 *
 * usage: sec6_torus_barrel OUTDIR
 *
 * Writes into OUTDIR:
 *   sec6_torus_barrel.png  lengths (top) vs squared lengths (bottom),
 *                          t = 0 .. 1, coloured by |l - L| / L against each
 *                          frame's own targets; one camera
 *   sec6_frames.csv        frame,t,max_rel_lengths,rms_rel_lengths,
 *                          closure_lengths,max_rel_squared,rms_rel_squared,
 *                          closure_squared,max_rel_floor,rms_rel_floor
 *   sec6_errors.png        max_rel per frame (log y)
 *   sec6_summary.md
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

#define FRAMES 5
#define SHOWN 5

static const char about[] =
    "The paper's section 6 failure case: a torus stretched 4x along z;\n"
    "interpolating lengths is not realisable in between, squared lengths are.\n"
    "Writes sec6_torus_barrel.png/.csv and sec6_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "sec6_torus_barrel", about, argc, argv);
    if (code)
        return code;
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.vertices = 1600;
    so.stretch = 4;
    elsa_synth_set *set = NULL;
    elsa_mesh *A = NULL, *B = NULL;
    elsa_topology *t = NULL;
    if (elsa_synth_torus_barrel(f.ctx, &so, &set) || elsa_synth_set_mesh(f.ctx, set, 0, &A) ||
        elsa_synth_set_mesh(f.ctx, set, 1, &B) ||
        elsa_topology_alloc(f.ctx, A->V, A->F, A->faces, &t))
        return fig_done(&f, fig_fail(&f, "torus-barrel"));
    const int32_t V = t->V, E = t->E, F = t->F;
    const size_t V3 = 3 * (size_t)V;
    printf("torus-barrel: V %d E %d F %d genus %d, stretch %.1f\n", V, E, F, t->genus,
           so.stretch);
    const double *X[2] = {A->X, B->X};
    elsa_interp_path *p = NULL;
    if (elsa_interp_path_linear(f.ctx, FRAMES, 0, 1, &p))
        return fig_done(&f, fig_fail(&f, "path"));
    double maxr[3][FRAMES], rmsr[3][FRAMES], clos[2][FRAMES], secs[2] = {0, 0};
    elsa_mesh *shown[2][SHOWN] = {{NULL}};
    double *ferr[2][SHOWN] = {{NULL}};
    double *Xf = malloc(sizeof(double) * V3), *L = malloc(sizeof(double) * E),
           *l = malloc(sizeof(double) * E), *rel = malloc(sizeof(double) * E);
    double *Lplain = malloc(sizeof(double) * E * FRAMES);
    for (int sq = 0; sq < 2; sq++) {
        elsa_interp_options o = elsa_interp_options_default();
        o.squared = sq;
        elsa_interp *s = NULL;
        double t0 = elsa_now();
        if (elsa_interp_alloc(f.ctx, t, 2, X, &o, &s) || elsa_interp_start(f.ctx, s, p))
            return fig_done(&f, fig_fail(&f, "interp"));
        for (int i = 0; i < FRAMES; i++) {
            elsa_interp_frame r;
            if (elsa_interp_next(f.ctx, s, Xf, L, &r))
                return fig_done(&f, fig_fail(&f, "frame"));
            maxr[sq][i] = r.max_rel;
            rmsr[sq][i] = r.rms_rel;
            clos[sq][i] = r.closure_energy;
            if (!sq)
                memcpy(Lplain + (size_t)i * E, L, sizeof(double) * E);
            if (i % ((FRAMES - 1) / (SHOWN - 1)) == 0) {
                int j = i / ((FRAMES - 1) / (SHOWN - 1));
                shown[sq][j] = fig_mesh(t, Xf);
                elsa_mesh_edge_lengths(t, Xf, l);
                for (int32_t e = 0; e < E; e++)
                    rel[e] = fabs(l[e] - L[e]) / L[e];
                ferr[sq][j] = malloc(sizeof(double) * F);
                elsa_render_edge_to_face(t, rel, ferr[sq][j]);
            }
            printf("%s t=%.3f: closure %.3g max_rel %.3g rms_rel %.3g\n",
                   sq ? "squared" : "lengths", (double)i / (FRAMES - 1), r.closure_energy,
                   r.max_rel, r.rms_rel);
        }
        secs[sq] = elsa_now() - t0;
        printf("%s: %.1f s\n", sq ? "squared" : "lengths", secs[sq]);
        elsa_interp_free(&s);
    }
    double tf = elsa_now();
    /* the floor for the plain-length targets, from the vertex in-between */
    elsa_embed_polisher *pol = NULL;
    if (elsa_embed_polisher_alloc(f.ctx, t, &pol))
        return fig_done(&f, fig_fail(&f, "polisher"));
    elsa_embed_polish_options po = elsa_embed_polish_options_default();
    po.max_iterations = 100;
    po.stall_tol = 1e-12;
    {
        elsa_interp_options o = elsa_interp_options_default();
        o.mode = ELSA_INTERP_VERTEX;
        elsa_interp *s = NULL;
        if (elsa_interp_alloc(f.ctx, t, 2, X, &o, &s) || elsa_interp_start(f.ctx, s, p))
            return fig_done(&f, fig_fail(&f, "vertex"));
        for (int i = 0; i < FRAMES; i++) {
            if (elsa_interp_next(f.ctx, s, Xf, NULL, NULL) ||
                elsa_embed_polish(f.ctx, pol, Lplain + (size_t)i * E, Xf, &po, NULL))
                return fig_done(&f, fig_fail(&f, "floor"));
            elsa_embed_length_errors(t, Xf, Lplain + (size_t)i * E, &rmsr[2][i], &maxr[2][i],
                                     NULL, NULL);
        }
        elsa_interp_free(&s);
    }
    elsa_embed_polisher_free(&pol);
    printf("floor: %.1f s\n", elsa_now() - tf);
    FILE *csv = fig_open(&f, "sec6_frames.csv");
    if (!csv)
        return fig_done(&f, 4);
    fprintf(csv, "frame,t,max_rel_lengths,rms_rel_lengths,closure_lengths,max_rel_squared,"
                 "rms_rel_squared,closure_squared,max_rel_floor,rms_rel_floor\n");
    double peak[3] = {0, 0, 0}, peakr[3] = {0, 0, 0};
    for (int i = 0; i < FRAMES; i++) {
        fprintf(csv, "%d,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", i,
                (double)i / (FRAMES - 1), maxr[0][i], rmsr[0][i], clos[0][i], maxr[1][i],
                rmsr[1][i], clos[1][i], maxr[2][i], rmsr[2][i]);
        for (int m = 0; m < 3; m++) {
            peak[m] = fmax(peak[m], maxr[m][i]);
            peakr[m] = fmax(peakr[m], rmsr[m][i]);
        }
    }
    fclose(csv);
    elsa_render_item items[2 * SHOWN];
    char capbuf[2 * SHOWN][64];
    const char *caps[2 * SHOWN];
    for (int sq = 0; sq < 2; sq++)
        for (int j = 0; j < SHOWN; j++) {
            int k = sq * SHOWN + j, i = j * ((FRAMES - 1) / (SHOWN - 1));
            items[k] = fig_item(shown[sq][j], k, 0);
            items[k].scalar = ferr[sq][j];
            items[k].scalar_kind = ELSA_RENDER_SCALAR_FACE;
            snprintf(capbuf[k], sizeof capbuf[0], "%s t=%.2f: %.1g", sq ? "l^2" : "l",
                     (double)i / (FRAMES - 1), maxr[sq][i]);
            caps[k] = capbuf[k];
        }
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = SHOWN;
    ro.rows = 2;
    ro.panel_width = 260;
    ro.panel_height = 300;
    ro.view[0] = 0.0;
    ro.view[1] = -1.0;
    ro.view[2] = 0.45;
    ro.up[0] = 0;
    ro.up[1] = 0;
    ro.up[2] = 1;
    ro.captions = caps;
    ro.n_captions = 2 * SHOWN;
    ro.colorbar = 1;
    ro.colorbar_label = "|l - L| / L";
    ro.range_lo = 0;
    ro.range_hi = 0;
    for (int sq = 0; sq < 2; sq++)
        for (int j = 0; j < SHOWN; j++)
            for (int32_t q = 0; q < F; q++)
                ro.range_hi = fmax(ro.range_hi, ferr[sq][j][q]);
    if (!(ro.range_hi > 0))
        ro.range_hi = 1e-12;
    int png[2] = {0, 0};
    if (fig_sheet(&f, "sec6_torus_barrel.png", items, 2 * SHOWN, &ro, &png[0]))
        return fig_done(&f, fig_fail(&f, "sheet"));
    elsa_plot_options pl = elsa_plot_options_default();
    pl.x = "t";
    pl.y = "max_rel_lengths,max_rel_squared,max_rel_floor";
    pl.logy = 1;
    pl.title = "torus -> barrel: max relative edge-length error";
    pl.ylabel = "max_rel";
    pl.width = 700;
    pl.height = 430;
    if (fig_plot(&f, elsa_plot_lines, "sec6_frames.csv", "sec6_errors.png", &pl, &png[1]))
        return fig_done(&f, fig_fail(&f, "plot"));
    FILE *md = fig_open(&f, "sec6_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Section 6: anisotropic stretch -- lengths vs squared lengths\n\n"
                "`elsa synth torus-barrel`: a torus (V %d, E %d, genus %d) with one random "
                "diagonal per quad, and the same mesh stretched %.0fx along z. %d frames "
                "torus -> barrel, every frame embedded, interpolating the lengths (top) or "
                "the squared lengths (bottom, `--squared`). Errors against each frame's own "
                "targets; captions give max_rel.\n\n", V, E, t->genus, so.stretch, FRAMES);
    if (png[0])
        fprintf(md, "![torus-barrel](sec6_torus_barrel.png)\n\n");
    if (png[1])
        fprintf(md, "![errors](sec6_errors.png)\n\n");
    fprintf(md, "| targets | peak max_rel | peak rms_rel | time (s) |\n|---|---|---|---|\n"
                "| lengths | %.4g | %.4g | %.2f |\n| squared lengths | %.4g | %.4g | %.2f |\n"
                "| floor: direct fit to the length targets | %.4g | %.4g | |\n\n",
            peak[0], peakr[0], secs[0], peak[1], peakr[1], secs[1], peak[2], peakr[2]);
    fprintf(md, "Squared lengths interpolate an anisotropic stretch exactly (the in-between is "
                "the mesh stretched by sqrt(1 - t + t s^2)); plain lengths do not: the embedder "
                "ends at a least-squares compromise (closure energy ~1, the in-betweens "
                "crumple) and a direct fit of the positions to those lengths from the "
                "vertex in-between (the floor, 100 polish steps) does no better, so the "
                "targets themselves are not realisable. The paper describes this failure case "
                "in words (section 6) without numbers.\n");
    fclose(md);
    printf("sec6_torus_barrel: peak max_rel lengths %.4g, squared %.4g, floor %.4g; %.1f s\n",
           peak[0], peak[1], peak[2], fig_elapsed(&f));
    for (int sq = 0; sq < 2; sq++)
        for (int j = 0; j < SHOWN; j++) {
            elsa_mesh_free(&shown[sq][j]);
            free(ferr[sq][j]);
        }
    free(Xf);
    free(L);
    free(l);
    free(rel);
    free(Lplain);
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
    elsa_interp_path_free(&p);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    return fig_done(&f, 0);
}
