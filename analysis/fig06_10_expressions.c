/* fig06_10_expressions: the paper's Figs. 6 and 10 -- expression change in
 * edge-length space.  Faces with expressions (ICT face model subjects composed
 * as `elsa synth ict` does, from ../shared/data/ict-face; else the synthetic
 * `elsa synth faces`, with a note) go into a store; lib/stats computes the
 * mean neutral shape and the mean neutral -> happy and neutral -> angry
 * differences over the subjects (elsa_stats_expression_run); the embedder
 * turns mean neutral, mean neutral + happy difference, mean neutral + angry
 * difference, and one subject's neutral + happy difference back into meshes.
 *
 * usage: fig06_10_expressions OUTDIR
 *
 * Writes into OUTDIR, per set TAG (synth, and ict when the data is there):
 *   fig06_10_TAG_expressions.png   mean neutral / happy / angry (top); a subject
 *                              neutral, given the mean happy change, and its
 *                              own happy face (bottom); one camera
 *   fig06_10_TAG_displacement.png  per-vertex displacement from the neutral mesh
 *                              (colour map): mean happy, mean angry, the
 *                              subject given happy
 *   fig06_10_TAG_expressions.csv   shape,closure_energy,rms_rel,max_rel,
 *                              rms_rel_edge,max_displacement,rms_displacement,
 *                              seconds
 *   fig06_10_summary.md
 * (the store is built in OUTDIR as fig06_10_TAG_faces.h5 and removed at the end)
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "figutil.h"
#include "synth.h"

#define SUBJECTS 8

enum { S_NEUTRAL, S_HAPPY, S_ANGRY, S_SUBJ_NEUTRAL, S_SUBJ_HAPPY, S_TRUE_HAPPY, N_SHAPES };
static const char *shape_name[N_SHAPES] = {"mean neutral", "mean + happy", "mean + angry",
                                           "subject neutral", "subject + happy",
                                           "subject's own happy"};

static double wrap(double a)
{
    return a - 2 * M_PI * floor((a + M_PI) / (2 * M_PI));
}

/* buf = fig06_10_<tag>_<what> */
static const char *fname(char *buf, size_t size, const char *tag, const char *what)
{
    snprintf(buf, size, "fig06_10_%s_%s", tag, what);
    return buf;
}

/* The whole experiment on one set of faces; files fig06_10_<tag>_*, a
 * section of the summary into md. */
static int run_faces(fig *fp, elsa_synth_set *set, const char *tag, const char *src, FILE *md)
{
    char name[128];
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(fp->ctx, set->V, set->F, set->faces, &t))
        return (fig_fail(fp, "topology"));
    const int32_t V = t->V, E = t->E;
    const size_t V3 = 3 * (size_t)V;
    printf("faces: %s: %d meshes, V %d E %d F %d\n", set->kind, set->n, V, E, t->F);
    /* the store */
    char spath[4200];
    fig_path(fp, spath, sizeof spath, fname(name, sizeof name, tag, "faces.h5"));
    elsa_store_options sto = elsa_store_options_default();
    sto.overwrite = 1;
    elsa_store *st = NULL;
    double *X = malloc(sizeof(double) * V3), *Xmean = calloc(V3, sizeof(double));
    double *Xtrue = malloc(sizeof(double) * V3);
    int n_neutral = 0;
    const char *subject0 = elsa_synth_set_label(set, 0, "subject");
    if (elsa_store_create(fp->ctx, spath, t, &sto, &st))
        return (fig_fail(fp, "store"));
    for (int32_t i = 0; i < set->n; i++) {
        const char *subj = elsa_synth_set_label(set, i, "subject");
        const char *expr = elsa_synth_set_label(set, i, "expression");
        if (elsa_synth_set_positions(fp->ctx, set, i, X) ||
            elsa_store_append(fp->ctx, st, set->names[i], X, NULL) ||
            elsa_store_label_set(fp->ctx, st, "subject", i, subj) ||
            elsa_store_label_set(fp->ctx, st, "expression", i, expr))
            return (fig_fail(fp, "store"));
        if (!strcmp(expr, "neutral")) {
            for (size_t j = 0; j < V3; j++)
                Xmean[j] += X[j];
            n_neutral++;
        }
        if (!strcmp(subj, subject0) && !strcmp(expr, "happy"))
            memcpy(Xtrue, X, sizeof(double) * V3);
    }
    for (size_t j = 0; j < V3; j++)
        Xmean[j] /= n_neutral;
    if (elsa_store_commit(fp->ctx, &st) ||
        elsa_store_open(fp->ctx, spath, ELSA_STORE_READ, NULL, &st))
        return (fig_fail(fp, "store"));
    /* the expression changes */
    elsa_stats_expression *xh = NULL, *xa = NULL;
    elsa_stats_expression_options eo = elsa_stats_expression_options_default();
    eo.from = "neutral";
    eo.to = "happy";
    if (elsa_stats_expression_run(fp->ctx, st, &eo, &xh))
        return (fig_fail(fp, "happy"));
    eo.to = "angry";
    if (elsa_stats_expression_run(fp->ctx, st, &eo, &xa))
        return (fig_fail(fp, "angry"));
    double *Ls = malloc(sizeof(double) * E), *bs = malloc(sizeof(double) * E);
    int64_t srow = -1;
    eo.to = "happy";
    if (elsa_stats_expression_subject(fp->ctx, st, &eo, subject0, Ls, bs, &srow))
        return (fig_fail(fp, "subject"));
    double *Xsub = malloc(sizeof(double) * V3);
    if (elsa_store_row(fp->ctx, st, ELSA_STORE_POSITIONS, srow, Xsub))
        return (fig_fail(fp, "subject"));
    printf("expression changes over %lld subjects (happy), %lld (angry); subject %s\n",
           (long long)xh->n_pairs, (long long)xa->n_pairs, subject0);
    /* targets and initial angles of the four embedded shapes */
    double *L[N_SHAPES], *B[N_SHAPES], *Xo[N_SHAPES];
    for (int k = 0; k < N_SHAPES; k++) {
        L[k] = malloc(sizeof(double) * E);
        B[k] = malloc(sizeof(double) * E);
        Xo[k] = malloc(sizeof(double) * V3);
    }
    for (int32_t e = 0; e < E; e++) {
        L[S_NEUTRAL][e] = xh->from_mean[e];
        B[S_NEUTRAL][e] = xh->from_bending[e];
        L[S_HAPPY][e] = xh->from_mean[e] + xh->delta[e];
        B[S_HAPPY][e] = wrap(xh->from_bending[e] + xh->bending_delta[e]);
        L[S_ANGRY][e] = xa->from_mean[e] + xa->delta[e];
        B[S_ANGRY][e] = wrap(xa->from_bending[e] + xa->bending_delta[e]);
        L[S_SUBJ_HAPPY][e] = Ls[e] + xh->delta[e];
        B[S_SUBJ_HAPPY][e] = wrap(bs[e] + xh->bending_delta[e]);
    }
    memcpy(Xo[S_SUBJ_NEUTRAL], Xsub, sizeof(double) * V3);
    memcpy(Xo[S_TRUE_HAPPY], Xtrue, sizeof(double) * V3);
    elsa_embed_plan *emb = NULL;
    if (elsa_embed_plan_alloc(fp->ctx, t, NULL, &emb))
        return (fig_fail(fp, "embedder"));
    elsa_embed_result res[N_SHAPES];
    memset(res, 0, sizeof res);
    int embedded[N_SHAPES] = {1, 1, 1, 0, 1, 0};
    int32_t clamped[N_SHAPES] = {0};
    for (int k = 0; k < N_SHAPES; k++) {
        if (!embedded[k])
            continue;
        int32_t bad = 0;
        if (elsa_mesh_lengths_check(fp->ctx, t, L[k], &bad)) {
            elsa_clamp_report cr;
            elsa_context_clear(fp->ctx);
            if (elsa_interp_clamp(fp->ctx, t, L[k], 1e-3, &cr))
                return (fig_fail(fp, shape_name[k]));
            clamped[k] = cr.clamped_faces;
        }
        /* the reference: the same change made in vertex space */
        const elsa_stats_expression *xk = k == S_ANGRY ? xa : xh;
        if (elsa_stats_expression_reference(fp->ctx, st, xk, k == S_SUBJ_HAPPY ? srow : -1,
                                            k == S_NEUTRAL ? 0.0 : 1.0, X) ||
            elsa_embed_plan_embed(fp->ctx, emb, L[k], B[k], X, Xo[k], &res[k]))
            return (fig_fail(fp, shape_name[k]));
        printf("%-16s closure %.3g max_rel %.3g rms_rel %.3g flips %d %.2f s%s\n",
               shape_name[k], res[k].closure_energy, res[k].max_rel, res[k].rms_rel,
               res[k].flipped, res[k].seconds_total, clamped[k] ? " (clamped)" : "");
    }
    /* displacements from the neutral mesh (the expressions' own neutral) */
    double *disp[3] = {NULL, NULL, NULL}, dmax[N_SHAPES] = {0}, drms[N_SHAPES] = {0};
    const int dfrom[N_SHAPES] = {-1, S_NEUTRAL, S_NEUTRAL, -1, S_SUBJ_NEUTRAL, S_SUBJ_NEUTRAL};
    for (int k = 0; k < N_SHAPES; k++) {
        if (dfrom[k] < 0)
            continue;
        double *d = malloc(sizeof(double) * V);
        dmax[k] = fig_displacement(V, Xo[k], Xo[dfrom[k]], d);
        for (int32_t v = 0; v < V; v++)
            drms[k] += d[v] * d[v] / V;
        drms[k] = sqrt(drms[k]);
        if (k == S_HAPPY)
            disp[0] = d;
        else if (k == S_ANGRY)
            disp[1] = d;
        else if (k == S_SUBJ_HAPPY)
            disp[2] = d;
        else
            free(d);
    }
    /* the subject given happy against its own happy face */
    double *Ytrue = malloc(sizeof(double) * V3), err_rms = 0;
    memcpy(Ytrue, Xtrue, sizeof(double) * V3);
    double *derr = malloc(sizeof(double) * V);
    if (elsa_rigid_align(fp->ctx, V, Ytrue, Xo[S_SUBJ_HAPPY], NULL))
        return (fig_fail(fp, "align"));
    double err_max = fig_displacement(V, Xo[S_SUBJ_HAPPY], Ytrue, derr);
    for (int32_t v = 0; v < V; v++)
        err_rms += derr[v] * derr[v] / V;
    err_rms = sqrt(err_rms);
    double diag = fig_diagonal(V, Xmean);
    printf("subject + mean happy vs its own happy face: RMS %.4g, max %.4g (diagonal %.4g); "
           "own happy vs own neutral: max %.4g\n", err_rms, err_max, diag, dmax[S_TRUE_HAPPY]);
    FILE *csv = fig_open(fp, fname(name, sizeof name, tag, "expressions.csv"));
    if (!csv)
        return 4;
    fprintf(csv, "shape,closure_energy,rms_rel,max_rel,rms_rel_edge,max_displacement,"
                 "rms_displacement,clamped_faces,seconds\n");
    for (int k = 0; k < N_SHAPES; k++)
        fprintf(csv, "%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.3f\n", shape_name[k],
                embedded[k] ? res[k].closure_energy : NAN, embedded[k] ? res[k].rms_rel : NAN,
                embedded[k] ? res[k].max_rel : NAN, embedded[k] ? res[k].rms_rel_edge : NAN,
                dmax[k], drms[k], clamped[k], embedded[k] ? res[k].seconds_total : 0.0);
    fclose(csv);
    /* figures */
    elsa_mesh *m[N_SHAPES];
    for (int k = 0; k < N_SHAPES; k++)
        m[k] = fig_mesh(t, Xo[k]);
    /* the subject row next to the means: moved sideways is not needed, each
     * panel has its own scene; one camera for all */
    elsa_render_item items[N_SHAPES];
    const int colour[N_SHAPES] = {0, 2, 1, 0, 2, 3};
    for (int k = 0; k < N_SHAPES; k++)
        items[k] = fig_item(m[k], k, colour[k]);
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = 3;
    ro.rows = 2;
    ro.panel_width = 340;
    ro.panel_height = 380;
    ro.captions = shape_name;
    ro.n_captions = N_SHAPES;
    int png[2] = {0, 0};
    if (fig_sheet(fp, fname(name, sizeof name, tag, "expressions.png"), items, N_SHAPES, &ro,
                  &png[0]))
        return (fig_fail(fp, "sheet"));
    elsa_render_item di[3] = {fig_item(m[S_HAPPY], 0, 0), fig_item(m[S_ANGRY], 1, 0),
                              fig_item(m[S_SUBJ_HAPPY], 2, 0)};
    for (int k = 0; k < 3; k++) {
        di[k].scalar = disp[k];
        di[k].scalar_kind = ELSA_RENDER_SCALAR_VERTEX;
    }
    const char *dcaps[3] = {"mean happy - mean neutral", "mean angry - mean neutral",
                            "subject + happy - subject"};
    ro.rows = 1;
    ro.captions = dcaps;
    ro.n_captions = 3;
    ro.colorbar = 1;
    ro.colorbar_label = "|displacement|";
    if (fig_sheet(fp, fname(name, sizeof name, tag, "displacement.png"), di, 3, &ro, &png[1]))
        return (fig_fail(fp, "displacement sheet"));
    fprintf(md, "## %s\n\nData: %s; %d meshes, V %d, E %d. In a store: `elsa_stats_expression_run` "
                "gives the mean neutral lengths and the mean neutral -> happy and neutral -> "
                "angry differences over the %lld subjects; the embedder (one per topology) "
                "turns mean neutral, mean neutral + each difference, and subject %s's neutral "
                "+ the happy difference into meshes (initial angles: the circular mean neutral "
                "angles plus the mean angle change; aligned to the mean neutral positions, "
                "the subject's to its own neutral).\n\n",
            tag, src, set->n, V, E, (long long)xh->n_pairs, subject0);
    if (png[0])
        fprintf(md, "![expressions](fig06_10_%s_expressions.png)\n\n", tag);
    if (png[1])
        fprintf(md, "Displacement from the neutral mesh, per vertex (one colour scale):\n\n"
                    "![displacement](fig06_10_%s_displacement.png)\n\n", tag);
    fprintf(md, "| shape | closure energy | max_rel | rms_rel | folded faces | clamped faces | "
                "max displacement | RMS displacement | time (s) |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < N_SHAPES; k++) {
        if (embedded[k])
            fprintf(md, "| %s | %.3g | %.3g | %.3g | %d | %d | %.4g | %.4g | %.2f |\n",
                    shape_name[k], res[k].closure_energy, res[k].max_rel, res[k].rms_rel,
                    res[k].flipped, clamped[k], dmax[k], drms[k], res[k].seconds_total);
        else
            fprintf(md, "| %s (input mesh) | | | | | | %.4g | %.4g | |\n", shape_name[k],
                    dmax[k], drms[k]);
    }
    int unfaithful = 0;
    for (int k = 0; k < N_SHAPES; k++)
        unfaithful += embedded[k] && (res[k].flipped > 0 || res[k].max_rel > 0.05);
    if (unfaithful)
        fprintf(md, "\n**Warning:** %d of the 4 embeddings fold faces against their initial "
                    "guess or miss a length by more than 5%%: they are least-squares "
                    "compromises, not realisations, and the pictures show creases (on ICT: "
                    "around the mouth, the eyes and the neck; not diagnosed further -- perhaps "
                    "the thin fan-split quads there make averaged lengths barely realisable).\n",
                unfaithful);
    fprintf(md, "\nSubject %s given the mean happy change against its own happy face (its "
                "own intensity differs from the mean's): RMS distance %.4g, largest %.4g "
                "(bounding-box diagonal %.4g). Displacements are from the neutral of the same "
                "row (mean or subject). The paper shows these figures without numbers.\n",
            subject0, err_rms, err_max, diag);

    elsa_store_close(&st);
    unlink(spath);
    for (int k = 0; k < N_SHAPES; k++) {
        elsa_mesh_free(&m[k]);
        free(L[k]);
        free(B[k]);
        free(Xo[k]);
    }
    for (int k = 0; k < 3; k++)
        free(disp[k]);
    free(derr);
    free(Ytrue);
    free(Ls);
    free(bs);
    free(Xsub);
    free(X);
    free(Xmean);
    free(Xtrue);
    elsa_embed_plan_free(&emb);
    elsa_stats_expression_free(&xh);
    elsa_stats_expression_free(&xa);
    elsa_topology_free(&t);
    return 0;
}

static const char about[] =
    "The paper's Figs. 6 and 10: mean neutral face and mean expression changes\n"
    "in edge-length space, embedded (ICT faces when ../shared/data has them, and\n"
    "synthetic faces). Writes fig06_10_*.png/.csv and fig06_10_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "fig06_10_expressions", about, argc, argv);
    if (code)
        return code;
    FILE *md = fig_open(&f, "fig06_10_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Figs. 6 and 10: expression change in edge-length space\n\n"
                "Two sets of faces: synthetic (`elsa synth faces`, %d subjects, V ~ 5000) and, "
                "when ../shared/data/ict-face is there, ICT face model subjects composed as "
                "`elsa synth ict` does (%d subjects, V 11,248).\n\n", SUBJECTS, SUBJECTS);
    elsa_synth_set *set = NULL;
    char model[4096], src[4400];
    code = fig_faces(&f, 0, SUBJECTS, model, sizeof model, &set);
    if (code)
        return fig_done(&f, code);
    snprintf(src, sizeof src, "synthetic faces (`elsa synth faces`), %d subjects", SUBJECTS);
    code = run_faces(&f, set, "synth", src, md);
    elsa_synth_set_free(&set);
    if (code)
        return fig_done(&f, code);
    code = fig_faces(&f, 1, SUBJECTS, model, sizeof model, &set);
    if (code > 0)
        return fig_done(&f, code);
    if (code == 0) {
        snprintf(src, sizeof src, "ICT face model (%s), %d subjects composed as `elsa synth "
                                  "ict` does", model, SUBJECTS);
        code = run_faces(&f, set, "ict", src, md);
        elsa_synth_set_free(&set);
        if (code)
            return fig_done(&f, code);
    } else {
        printf("fig06_10_expressions: %s absent (set ELSA_DATA): ICT faces skipped\n", model);
        fprintf(md, "ICT faces: %s absent; skipped.\n", model);
    }
    fclose(md);
    printf("fig06_10_expressions: %.1f s\n", fig_elapsed(&f));
    return fig_done(&f, 0);
}
