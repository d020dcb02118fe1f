/* table1_sizes: the paper's Table 1 -- mesh sizes, embedding time and
 * closure energy, next to the paper's numbers.  For meshes of the paper's
 * sizes (synthetic: the arm, elsa synth arm ~2.5k; bent ellipsoids of 10,242
 * and 16,002 vertices, elsa synth bend, standing in for the hand and the
 * centaur; a synthetic face of 58,327 vertices, elsa synth faces) and, when
 * ../shared/data has them, the real hand gestures and the horse, the target
 * is the midpoint of two poses in edge-length space (w = 0.5, 0.5; initial
 * angles the circular mean of the two poses' angles, as elsa interp makes
 * them) and one embedding is timed (elsa_embed_plan_embed: dihedral solve,
 * frames, positions, polish).
 *
 * usage: table1_sizes OUTDIR
 *
 * Writes into OUTDIR:
 *   table1_sizes.csv    mesh,source,V,E,F,seconds_analysis,seconds,
 *                       seconds_dihedral,iterations,closure_energy,max_rel,
 *                       rms_rel,rms_rel_edge,paper_V,paper_minutes,
 *                       paper_closure
 *   table1_sizes.png    the embedded midpoints (each panel framed alone)
 *   table1_summary.md
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

#define MAX_ROWS 6

typedef struct row {
    char mesh[32], source[160];
    int32_t V, E, F;
    double analysis, seconds, dihedral, closure, max_rel, rms_rel, rms_rel_edge;
    int iterations;
    double paper_V, paper_min, paper_closure; /* NaN: not in the paper */
    elsa_mesh *out;
} row;

static int embed_mid(fig *f, const elsa_mesh *A, const elsa_mesh *B, row *r)
{
    elsa_topology *t = NULL;
    int rc = elsa_topology_alloc(f->ctx, A->V, A->F, A->faces, &t);
    if (rc)
        return rc;
    r->V = t->V;
    r->E = t->E;
    r->F = t->F;
    const double *X[2] = {A->X, B->X};
    elsa_interp *s = NULL;
    /* the interpolator only for the targets and the combined angles: no
     * embedder analysis is timed twice (it is made here, below) */
    elsa_interp_options io = elsa_interp_options_default();
    io.mode = ELSA_INTERP_VERTEX;
    double *L = malloc(sizeof(double) * t->E), *beta = malloc(sizeof(double) * t->E);
    double *Xo = malloc(sizeof(double) * 3 * (size_t)t->V);
    const double w[2] = {0.5, 0.5};
    elsa_embed_plan *emb = NULL;
    elsa_embed_result res;
    rc = elsa_interp_alloc(f->ctx, t, 2, X, &io, &s);
    if (!rc)
        rc = elsa_interp_targets(f->ctx, s, w, L, beta, NULL);
    double t0 = elsa_now();
    if (!rc)
        rc = elsa_embed_plan_alloc(f->ctx, t, NULL, &emb);
    r->analysis = elsa_now() - t0;
    /* the reference: the same midpoint in vertex space (as `elsa embed`) */
    double *ref = malloc(sizeof(double) * 3 * (size_t)t->V);
    if (!rc)
        rc = elsa_interp_blend_positions(f->ctx, t->V, 2, X, w, ref);
    if (!rc)
        rc = elsa_embed_plan_embed(f->ctx, emb, L, beta, ref, Xo, &res);
    free(ref);
    if (!rc) {
        r->seconds = res.seconds_total;
        r->dihedral = res.seconds_dihedral;
        r->iterations = res.dihedral.iterations;
        r->closure = res.closure_energy;
        r->max_rel = res.max_rel;
        r->rms_rel = res.rms_rel;
        r->rms_rel_edge = res.rms_rel_edge;
        r->out = fig_mesh(t, Xo);
        printf("%-8s V %6d: analysis %.2f s, embedding %.2f s (dihedral %.2f s, %d steps), "
               "closure %.4g, max_rel %.3g, rms_rel %.3g\n", r->mesh, r->V, r->analysis,
               r->seconds, r->dihedral, r->iterations, r->closure, r->max_rel, r->rms_rel);
    }
    elsa_embed_plan_free(&emb);
    elsa_interp_free(&s);
    free(L);
    free(beta);
    free(Xo);
    elsa_topology_free(&t);
    return rc;
}

static int synth_row(fig *f, const char *kind, int32_t vertices, row *r)
{
    elsa_synth_set *set = NULL;
    int rc, ia = 0, ib = 1;
    if (!strcmp(kind, "arm")) {
        elsa_synth_shape_options so = elsa_synth_shape_options_default();
        so.vertices = vertices;
        rc = elsa_synth_arm(f->ctx, &so, &set);
        ib = 2;
        snprintf(r->source, sizeof r->source, "synth arm: straight / arc bend 90 deg");
    } else if (!strcmp(kind, "bend")) {
        elsa_synth_shape_options so = elsa_synth_shape_options_default();
        so.vertices = vertices;
        rc = elsa_synth_bend(f->ctx, &so, &set);
        snprintf(r->source, sizeof r->source, "synth bend: ellipsoid 0 / 90 deg");
    } else {
        elsa_synth_faces_options fo = elsa_synth_faces_options_default();
        fo.subjects = 1;
        fo.vertices = vertices;
        fo.expressions = (1u << ELSA_SYNTH_NEUTRAL) | (1u << ELSA_SYNTH_HAPPY);
        rc = elsa_synth_faces(f->ctx, &fo, &set);
        snprintf(r->source, sizeof r->source, "synth faces: neutral / happy");
    }
    elsa_mesh *A = NULL, *B = NULL;
    if (!rc)
        rc = elsa_synth_set_mesh(f->ctx, set, ia, &A);
    if (!rc)
        rc = elsa_synth_set_mesh(f->ctx, set, ib, &B);
    if (!rc)
        rc = embed_mid(f, A, B, r);
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
    elsa_synth_set_free(&set);
    return rc;
}

static int file_row(fig *f, const char *a, const char *b, row *r, int *ran)
{
    char pa[4096], pb[4096];
    *ran = 0;
    if (!fig_data(pa, sizeof pa, a) || !fig_data(pb, sizeof pb, b)) {
        printf("table1_sizes: %s absent: row %s skipped\n", pa, r->mesh);
        return 0;
    }
    elsa_mesh *A = NULL, *B = NULL;
    int rc = elsa_mesh_read(f->ctx, pa, NULL, &A, NULL);
    if (!rc)
        rc = elsa_mesh_read(f->ctx, pb, NULL, &B, NULL);
    snprintf(r->source, sizeof r->source, "%s / %s", a, b);
    if (!rc)
        rc = embed_mid(f, A, B, r);
    *ran = !rc;
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
    return rc;
}

static void paper(row *r, const char *name, double V, double minutes, double closure)
{
    snprintf(r->mesh, sizeof r->mesh, "%s", name);
    r->paper_V = V;
    r->paper_min = minutes;
    r->paper_closure = closure;
}

static const char about[] =
    "The paper's Table 1: embedding time and closure energy of two-pose\n"
    "midpoints at the paper's mesh sizes (synthetic, and the real hand and horse\n"
    "when ../shared/data has them). Writes table1_sizes.csv and table1_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "table1_sizes", about, argc, argv);
    if (code)
        return code;
    static row rows[MAX_ROWS];
    int n = 0, ran = 0;
    paper(&rows[n], "arm-sized", 2502, 3.9, 0.053);
    if (synth_row(&f, "arm", 2500, &rows[n]))
        return fig_done(&f, fig_fail(&f, "arm"));
    n++;
    paper(&rows[n], "hand-sized", 10000, 9.1, 0.172);
    if (synth_row(&f, "bend", 10242, &rows[n]))
        return fig_done(&f, fig_fail(&f, "hand-sized bend"));
    n++;
    paper(&rows[n], "centaur-sized", 15768, NAN, 2.601);
    if (synth_row(&f, "bend", 16002, &rows[n]))
        return fig_done(&f, fig_fail(&f, "centaur-sized bend"));
    n++;
    paper(&rows[n], "face-sized", 58327, 20.6, 0.077);
    if (synth_row(&f, "faces", 58327, &rows[n]))
        return fig_done(&f, fig_fail(&f, "face"));
    n++;
    paper(&rows[n], "hand gestures", NAN, NAN, NAN);
    if (file_row(&f, "hand-gestures/0.off", "hand-gestures/5.off", &rows[n], &ran))
        return fig_done(&f, fig_fail(&f, "hand gestures"));
    n += ran;
    paper(&rows[n], "horse", NAN, NAN, NAN);
    if (file_row(&f, "horse-poses/horse-01.obj", "horse-poses/horse-06.obj", &rows[n], &ran))
        return fig_done(&f, fig_fail(&f, "horse"));
    n += ran;
    FILE *csv = fig_open(&f, "table1_sizes.csv");
    if (!csv)
        return fig_done(&f, 4);
    fprintf(csv, "mesh,source,V,E,F,seconds_analysis,seconds,seconds_dihedral,iterations,"
                 "closure_energy,max_rel,rms_rel,rms_rel_edge,paper_V,paper_minutes,"
                 "paper_closure\n");
    for (int i = 0; i < n; i++) {
        const row *r = &rows[i];
        fprintf(csv, "%s,%s,%d,%d,%d,%.3f,%.3f,%.3f,%d,%.6g,%.6g,%.6g,%.6g,%.0f,%.1f,%.3f\n",
                r->mesh, r->source, r->V, r->E, r->F, r->analysis, r->seconds, r->dihedral,
                r->iterations, r->closure, r->max_rel, r->rms_rel, r->rms_rel_edge, r->paper_V,
                r->paper_min, r->paper_closure);
    }
    fclose(csv);
    elsa_render_item items[MAX_ROWS];
    char capbuf[MAX_ROWS][64];
    const char *caps[MAX_ROWS];
    for (int i = 0; i < n; i++) {
        items[i] = fig_item(rows[i].out, i, i);
        snprintf(capbuf[i], sizeof capbuf[0], "%.24s V %d", rows[i].mesh, (int)rows[i].V);
        caps[i] = capbuf[i];
    }
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = n > 4 ? 3 : n;
    ro.rows = (n + ro.cols - 1) / ro.cols;
    ro.panel_width = ro.panel_height = 300;
    ro.fit = ELSA_RENDER_FIT_PANEL;
    ro.view[0] = 0.35;
    ro.view[1] = 0.3;
    ro.view[2] = 1;
    ro.captions = caps;
    ro.n_captions = n;
    int png = 0;
    if (fig_sheet(&f, "table1_sizes.png", items, n, &ro, &png))
        return fig_done(&f, fig_fail(&f, "sheet"));
    FILE *md = fig_open(&f, "table1_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Table 1: sizes, embedding times and closure energies\n\n"
                "Target of every row: the midpoint of two poses in edge-length space "
                "(lengths averaged, initial bending angles the circular mean), embedded once "
                "by `elsa_embed_plan_embed` (Levenberg-Marquardt closure solve on CHOLMOD, "
                "frames, positions, polish), cold (no previous frame). Time = the embedding; "
                "the one-time analysis of the topology (symbolic factorisations) is listed "
                "apart. The paper's meshes are not available here: synthetic meshes of the "
                "paper's sizes stand in (the hand and the centaur by bent ellipsoids), so "
                "closure energies compare in magnitude only -- they depend on how far the "
                "target is from realisable.\n\n");
    if (png)
        fprintf(md, "![embedded midpoints](table1_sizes.png)\n\n");
    fprintf(md, "| mesh | source | V | E | analysis (s) | time (s) | closure energy | max_rel | "
                "rms_rel | paper V | paper time (min) | paper closure |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < n; i++) {
        const row *r = &rows[i];
        char pv[32] = "-", pm[32] = "-", pc[32] = "-";
        if (!isnan(r->paper_V))
            snprintf(pv, sizeof pv, "%.0f", r->paper_V);
        if (!isnan(r->paper_min))
            snprintf(pm, sizeof pm, "%.1f", r->paper_min);
        if (!isnan(r->paper_closure))
            snprintf(pc, sizeof pc, "%.3f", r->paper_closure);
        fprintf(md, "| %s | %s | %d | %d | %.2f | %.2f | %.3g | %.3g | %.3g | %s | %s | %s |\n",
                r->mesh, r->source, r->V, r->E, r->analysis, r->seconds, r->closure,
                r->max_rel, r->rms_rel, pv, pm, pc);
    }
    fprintf(md, "\nPaper (Table 1): arm 2,502 V 3.9 min 0.053; hand 10,000 V 9.1 min 0.172; "
                "centaur 15,768 V (time not given) 2.601; face 58,327 V 20.6 min 0.077 "
                "(L-BFGS on the closure energy). Times here are wall seconds on a shared "
                "2-core machine.\n\n"
                "Reading the closure energies: the midpoint of two arc bends (arm, bent "
                "ellipsoids) is itself (to rounding) an arc bend of half the angle, so those "
                "targets are realisable and the solve reaches ~1e-26; the real poses (hand "
                "gestures, horse) and the face give non-realisable midpoints, closer to the "
                "paper's situation. The face row has V %d (the nearest hexagonal-lattice size "
                "to 58,327).\n", n > 3 ? rows[3].V : 0);
    fclose(md);
    printf("table1_sizes: %.1f s\n", fig_elapsed(&f));
    for (int i = 0; i < n; i++)
        elsa_mesh_free(&rows[i].out);
    return fig_done(&f, 0);
}
