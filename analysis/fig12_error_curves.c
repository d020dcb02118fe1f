/* fig12_error_curves: the paper's Fig. 12 -- edge-length errors along a
 * 100-frame sequence between two poses, per frame: max_rel and rms_rel
 * (DESIGN.md section 4, against the frame's interpolated target lengths)
 * for
 *   full    every frame embedded (lib/interp, one embedder, warm start),
 *   key20   key frames every 20, linear reconstruction in between,
 *   vertex  linear interpolation of the aligned positions,
 *   floor   the best direct fit of positions to the frame's targets
 *           (elsa_embed_polish from the vertex-interpolated mesh, many iterations),
 * the same four runs as analysis/bench_interp.c (which prints them as a
 * benchmark); this program adds the figures.  Sets: the hand (hand-gestures
 * 0 -> 5) and the horse (horse-01 -> horse-06) when ../shared/data has them,
 * else the synthetic arm straight -> arc bend (with a note).
 *
 * usage: fig12_error_curves OUTDIR     (FIG_SETS=hand: the hand only; the
 *                                     horse's 100 frames take longest)
 *
 * Writes into OUTDIR, per set S:
 *   fig12_S.csv            frame,t,max_rel_full,max_rel_key20,max_rel_vertex,
 *                          max_rel_floor,rms_rel_full,rms_rel_key20,
 *                          rms_rel_vertex,rms_rel_floor,closure_full,
 *                          seconds_full (floor: NaN where not computed)
 *   fig12_S_max_rel.png, fig12_S_rms_rel.png   the curves (log y)
 *   fig12_S_frames.png     frames 0, 25, 50, 75, 99 of full and vertex
 * and fig12_summary.md.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

#define FRAMES 100
#define KEY 20
enum { M_FULL, M_KEY, M_VERTEX, M_FLOOR, N_MODES };
static const char *mode_name[N_MODES] = {"full", "key20", "vertex", "floor"};

typedef struct set_result {
    char name[32], what[160];
    int32_t V, E;
    double max_rel[N_MODES][FRAMES], rms_rel[N_MODES][FRAMES];
    double closure[FRAMES], seconds[FRAMES], secs[N_MODES];
    double peak_max[N_MODES], peak_rms[N_MODES];
    int png;
} set_result;

static int run_set(fig *f, const char *name, const char *what, const elsa_mesh *A,
                   const elsa_mesh *B, int floor_every, int floor_iterations, set_result *r,
                   const char *view)
{
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    snprintf(r->what, sizeof r->what, "%s", what);
    elsa_topology *t = NULL;
    int rc = elsa_topology_alloc(f->ctx, A->V, A->F, A->faces, &t);
    if (rc)
        return rc;
    r->V = t->V;
    r->E = t->E;
    const size_t V3 = 3 * (size_t)t->V, E = (size_t)t->E;
    double *Xv = malloc(sizeof(double) * V3 * FRAMES), *Lv = malloc(sizeof(double) * E * FRAMES);
    double *Xf = malloc(sizeof(double) * V3);
    const int shown[5] = {0, 25, 50, 75, FRAMES - 1};
    elsa_mesh *sm[2][5] = {{NULL}};
    const double *X[2] = {A->X, B->X};
    elsa_interp_path *p = NULL;
    rc = elsa_interp_path_linear(f->ctx, FRAMES, 0, 1, &p);
    for (int m = 0; !rc && m < M_FLOOR; m++) {
        elsa_interp_options o = elsa_interp_options_default();
        o.mode = m == M_VERTEX ? ELSA_INTERP_VERTEX : ELSA_INTERP_EMBED;
        o.keyframe_every = m == M_KEY ? KEY : 1;
        elsa_interp *s = NULL;
        double t0 = elsa_now();
        rc = elsa_interp_alloc(f->ctx, t, 2, X, &o, &s);
        if (!rc)
            rc = elsa_interp_start(f->ctx, s, p);
        for (int i = 0; !rc && i < FRAMES; i++) {
            elsa_interp_frame fr;
            double *Xi = m == M_VERTEX ? Xv + i * V3 : Xf;
            rc = elsa_interp_next(f->ctx, s, Xi, m == M_VERTEX ? Lv + i * E : NULL, &fr);
            if (rc)
                break;
            r->max_rel[m][i] = fr.max_rel;
            r->rms_rel[m][i] = fr.rms_rel;
            if (m == M_FULL) {
                r->closure[i] = fr.closure_energy;
                r->seconds[i] = fr.seconds;
            }
            for (int j = 0; j < 5; j++)
                if (shown[j] == i && m != M_KEY)
                    sm[m == M_VERTEX][j] = fig_mesh(t, Xi);
        }
        r->secs[m] = elsa_now() - t0;
        elsa_interp_free(&s);
        printf("  %s %s: %.1f s\n", name, mode_name[m], r->secs[m]);
        fflush(stdout);
    }
    /* the floor, from the vertex-interpolated mesh (as bench_interp does) */
    elsa_embed_polisher *pol = NULL;
    if (!rc)
        rc = elsa_embed_polisher_alloc(f->ctx, t, &pol);
    elsa_embed_polish_options po = elsa_embed_polish_options_default();
    po.max_iterations = floor_iterations;
    po.stall_tol = 1e-12;
    double t0 = elsa_now();
    for (int i = 0; !rc && i < FRAMES; i++) {
        r->max_rel[M_FLOOR][i] = r->rms_rel[M_FLOOR][i] = NAN;
        if (i % floor_every && i != FRAMES - 1)
            continue;
        rc = elsa_embed_polish(f->ctx, pol, Lv + i * E, Xv + i * V3, &po, NULL);
        elsa_embed_length_errors(t, Xv + i * V3, Lv + i * E, &r->rms_rel[M_FLOOR][i],
                                 &r->max_rel[M_FLOOR][i], NULL, NULL);
    }
    r->secs[M_FLOOR] = elsa_now() - t0;
    elsa_embed_polisher_free(&pol);
    if (rc)
        goto done;
    for (int m = 0; m < N_MODES; m++)
        for (int i = 0; i < FRAMES; i++)
            if (!isnan(r->max_rel[m][i])) {
                r->peak_max[m] = fmax(r->peak_max[m], r->max_rel[m][i]);
                r->peak_rms[m] = fmax(r->peak_rms[m], r->rms_rel[m][i]);
            }
    char file[96];
    snprintf(file, sizeof file, "fig12_%s.csv", name);
    FILE *csv = fig_open(f, file);
    if (!csv) {
        rc = elsa_error(f->ctx, ELSA_EIO, "cannot write %s", file);
        goto done;
    }
    fprintf(csv, "frame,t,max_rel_full,max_rel_key20,max_rel_vertex,max_rel_floor,rms_rel_full,"
                 "rms_rel_key20,rms_rel_vertex,rms_rel_floor,closure_full,seconds_full\n");
    for (int i = 0; i < FRAMES; i++) {
        fprintf(csv, "%d,%.4f", i, (double)i / (FRAMES - 1));
        for (int m = 0; m < N_MODES; m++)
            fprintf(csv, isnan(r->max_rel[m][i]) ? ",NaN" : ",%.6g", r->max_rel[m][i]);
        for (int m = 0; m < N_MODES; m++)
            fprintf(csv, isnan(r->rms_rel[m][i]) ? ",NaN" : ",%.6g", r->rms_rel[m][i]);
        fprintf(csv, ",%.6g,%.4f\n", r->closure[i], r->seconds[i]);
    }
    fclose(csv);
    elsa_plot_options pl = elsa_plot_options_default();
    char title[160], png[96];
    pl.x = "frame";
    pl.y = "max_rel_full,max_rel_key20,max_rel_vertex,max_rel_floor";
    pl.logy = 1;
    pl.width = 760;
    pl.height = 460;
    pl.ylabel = "max_rel = max |l - L| / L";
    snprintf(title, sizeof title, "%s: max relative edge-length error per frame", name);
    pl.title = title;
    snprintf(png, sizeof png, "fig12_%s_max_rel.png", name);
    int w1 = 0, w2 = 0, w3 = 0;
    rc = fig_plot(f, elsa_plot_lines, file, png, &pl, &w1);
    if (!rc) {
        pl.y = "rms_rel_full,rms_rel_key20,rms_rel_vertex,rms_rel_floor";
        pl.ylabel = "rms_rel = sqrt(sum (l - L)^2) / sum L";
        snprintf(title, sizeof title, "%s: rms_rel per frame", name);
        snprintf(png, sizeof png, "fig12_%s_rms_rel.png", name);
        rc = fig_plot(f, elsa_plot_lines, file, png, &pl, &w2);
    }
    if (!rc) {
        elsa_render_item items[10];
        char capbuf[10][48];
        const char *caps[10];
        for (int m = 0; m < 2; m++)
            for (int j = 0; j < 5; j++) {
                items[5 * m + j] = fig_item(sm[m][j], 5 * m + j, m ? 1 : 0);
                snprintf(capbuf[5 * m + j], sizeof capbuf[0], "%s frame %d",
                         m ? "vertex" : "full", shown[j]);
                caps[5 * m + j] = capbuf[5 * m + j];
            }
        elsa_render_options ro = elsa_render_options_default();
        ro.cols = 5;
        ro.rows = 2;
        ro.panel_width = 240;
        ro.panel_height = 220;
        ro.captions = caps;
        ro.n_captions = 10;
        if (view)
            elsa_render_view_parse(view, ro.view, ro.up);
        snprintf(png, sizeof png, "fig12_%s_frames.png", name);
        rc = fig_sheet(f, png, items, 10, &ro, &w3);
    }
    r->png = w1 && w2 && w3;
done:
    for (int m = 0; m < 2; m++)
        for (int j = 0; j < 5; j++)
            elsa_mesh_free(&sm[m][j]);
    elsa_interp_path_free(&p);
    free(Xv);
    free(Lv);
    free(Xf);
    elsa_topology_free(&t);
    return rc;
}

static int run_files(fig *f, const char *name, const char *a, const char *b, int floor_every,
                     int floor_iterations, const char *view, set_result *r, int *ran)
{
    char pa[4096], pb[4096];
    *ran = 0;
    if (!fig_data(pa, sizeof pa, a) || !fig_data(pb, sizeof pb, b)) {
        printf("fig12_error_curves: %s or %s absent (set ELSA_DATA): %s skipped\n", pa, pb,
               name);
        return 0;
    }
    elsa_mesh *A = NULL, *B = NULL;
    int rc = elsa_mesh_read(f->ctx, pa, NULL, &A, NULL);
    if (!rc)
        rc = elsa_mesh_read(f->ctx, pb, NULL, &B, NULL);
    char what[160];
    snprintf(what, sizeof what, "%s -> %s", a, b);
    printf("%s: %s, V %d\n", name, what, A ? A->V : 0);
    if (!rc)
        rc = run_set(f, name, what, A, B, floor_every, floor_iterations, r, view);
    *ran = !rc;
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
    return rc;
}

static const char about[] =
    "The paper's Fig. 12: max_rel and rms_rel along a 100-frame sequence for\n"
    "every frame embedded, key frames every 20, vertex interpolation and the\n"
    "floor (hand and horse, else the synthetic arm; FIG_SETS=hand skips the\n"
    "horse, ~15 min). Writes fig12_*.csv, fig12_*.png and fig12_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "fig12_error_curves", about, argc, argv);
    if (code)
        return code;
    static set_result res[3];
    int n = 0, ran = 0;
    const char *sets = getenv("FIG_SETS"); /* e.g. "hand": skip the (slow) horse */
    if (!sets || !*sets)
        sets = "hand,horse";
    if (strstr(sets, "hand")) {
        if (run_files(&f, "hand", "hand-gestures/0.off", "hand-gestures/5.off", 5, 300, NULL,
                      &res[n], &ran))
            return fig_done(&f, fig_fail(&f, "hand"));
        n += ran;
    }
    if (strstr(sets, "horse")) {
        if (run_files(&f, "horse", "horse-poses/horse-01.obj", "horse-poses/horse-06.obj", 10,
                      150, "left", &res[n], &ran))
            return fig_done(&f, fig_fail(&f, "horse"));
        n += ran;
    }
    if (!n) {
        printf("fig12_error_curves: no real poses: using the synthetic arm straight -> arc "
               "bend\n");
        elsa_synth_shape_options so = elsa_synth_shape_options_default();
        elsa_synth_set *set = NULL;
        elsa_mesh *A = NULL, *B = NULL;
        if (elsa_synth_arm(f.ctx, &so, &set) || elsa_synth_set_mesh(f.ctx, set, 0, &A) ||
            elsa_synth_set_mesh(f.ctx, set, 2, &B) ||
            run_set(&f, "arm", "synthetic arm straight -> arc bend", A, B, 5, 300, &res[n],
                    NULL))
            return fig_done(&f, fig_fail(&f, "arm"));
        n++;
        elsa_mesh_free(&A);
        elsa_mesh_free(&B);
        elsa_synth_set_free(&set);
    }
    FILE *md = fig_open(&f, "fig12_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md,
            "# Fig. 12: error curves along %d-frame sequences\n\n"
            "Per frame, against the frame's interpolated target lengths L: max_rel = "
            "max |l - L| / L and rms_rel = sqrt(sum (l - L)^2) / sum L for every frame "
            "embedded (full), key frames every %d with linear reconstruction between "
            "(key20), linear vertex interpolation of the aligned poses (vertex), and the "
            "floor: the best direct fit of vertex positions to the targets from the "
            "vertex-interpolated mesh (elsa_embed_polish; every 5th frame on the hand, every "
            "10th on the horse). The same runs as `analysis/bench_interp`.\n\n",
            FRAMES, KEY);
    for (int s = 0; s < n; s++) {
        const set_result *r = &res[s];
        fprintf(md, "## %s: %s (V %d, E %d)\n\n", r->name, r->what, r->V, r->E);
        if (r->png)
            fprintf(md, "![max_rel](fig12_%s_max_rel.png)\n![rms_rel](fig12_%s_rms_rel.png)\n\n"
                        "![frames](fig12_%s_frames.png)\n\n", r->name, r->name, r->name);
        fprintf(md, "| mode | peak max_rel | peak rms_rel | time (s) |\n|---|---|---|---|\n");
        for (int m = 0; m < N_MODES; m++)
            fprintf(md, "| %s | %.4g | %.4g | %.1f |\n", mode_name[m], r->peak_max[m],
                    r->peak_rms[m], r->secs[m]);
        fprintf(md, "\n");
        printf("%s: peak max_rel full %.4g key20 %.4g vertex %.4g floor %.4g; peak rms_rel "
               "full %.4g key20 %.4g vertex %.4g floor %.4g\n", r->name, r->peak_max[0],
               r->peak_max[1], r->peak_max[2], r->peak_max[3], r->peak_rms[0], r->peak_rms[1],
               r->peak_rms[2], r->peak_rms[3]);
    }
    fprintf(md, "The paper (Fig. 12, its own sequences): rms_rel peaks at 0.75%% for its "
                "method and 0.5%% for Winkler et al.; max_rel peaks at 15%% and 40%%. Per-frame "
                "values: `fig12_<set>.csv`.\n");
    fclose(md);
    printf("fig12_error_curves: %.1f s\n", fig_elapsed(&f));
    return fig_done(&f, 0);
}
