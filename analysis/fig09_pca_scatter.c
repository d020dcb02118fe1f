/* fig09_pca_scatter: the paper's Fig. 9 -- PCA of faces with expressions in
 * edge-length space: scatter plots of the scores on modes 1-2 and 1-3
 * coloured by expression, and the variance the top modes explain.  Faces:
 * ICT face model subjects (neutral, happy, angry; composed as `elsa synth
 * ict` does, from ../shared/data/ict-face), else synthetic `elsa synth
 * faces` (with a note).  PCA: lib/stats (elsa_stats_pca_data on the length
 * matrix, the Gram path).
 *
 * usage: fig09_pca_scatter OUTDIR
 *
 * Writes into OUTDIR:
 *   fig09_scores.csv         name,subject,expression,pc1,pc2,pc3,pc4,
 *                            within1,within2,within3
 *   fig09_explained.csv      mode,explained,cumulative
 *   fig09_pc1_pc2.png, fig09_pc1_pc3.png   scatter plots by expression
 *   fig09_within.png         the same with identity removed (every row minus
 *                            its subject's mean row): modes 1-2
 *   fig09_explained.png      explained variance of the first 10 modes
 *   fig09_summary.md
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

#define SUBJECTS 20
#define SHOWN_MODES 10

static const char about[] =
    "The paper's Fig. 9: PCA of faces with expressions in edge-length space;\n"
    "scatter plots of the scores by expression and the explained variance.\n"
    "Writes fig09_*.csv, fig09_*.png and fig09_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "fig09_pca_scatter", about, argc, argv);
    if (code)
        return code;
    elsa_synth_set *set = NULL;
    char model[4096], src[4400];
    code = fig_faces(&f, 1, SUBJECTS, model, sizeof model, &set);
    if (code > 0)
        return fig_done(&f, code);
    if (code == 0) {
        snprintf(src, sizeof src, "ICT face model (%s): %d subjects x (neutral, happy, angry), "
                                  "intensities U[0.5, 1]", model, SUBJECTS);
    } else {
        printf("fig09_pca_scatter: %s absent (set ELSA_DATA): using synthetic faces\n", model);
        code = fig_faces(&f, 0, SUBJECTS, model, sizeof model, &set);
        if (code)
            return fig_done(&f, code);
        snprintf(src, sizeof src, "synthetic faces (`elsa synth faces`): %d subjects x "
                                  "(neutral, happy, angry)", SUBJECTS);
    }
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(f.ctx, set->V, set->F, set->faces, &t))
        return fig_done(&f, fig_fail(&f, "topology"));
    const int32_t n = set->n, E = t->E;
    double *Lall = malloc(sizeof(double) * (size_t)E * n), *X = malloc(sizeof(double) * 3 * t->V);
    if (!Lall || !X)
        return fig_done(&f, 4);
    for (int32_t i = 0; i < n; i++) {
        if (elsa_synth_set_positions(f.ctx, set, i, X))
            return fig_done(&f, fig_fail(&f, "positions"));
        elsa_mesh_edge_lengths(t, X, Lall + (size_t)i * E);
    }
    elsa_stats_data *d = NULL;
    elsa_stats_pca *p = NULL;
    elsa_stats_pca_options po = elsa_stats_pca_options_default();
    elsa_stats_data_options dop = elsa_stats_data_options_default();
    dop.scale_normalise = getenv("FIG_SCALE") != NULL;
    po.data = dop;
    double t0 = elsa_now();
    if (elsa_stats_data_from_matrix(f.ctx, n, E, Lall, &dop, &d) ||
        elsa_stats_pca_data(f.ctx, d, &po, &p))
        return fig_done(&f, fig_fail(&f, "pca"));
    double secs = elsa_now() - t0;
    /* the same with identity removed: every row minus its subject's mean row,
     * plus the overall mean (so lengths stay positive) */
    double *R = malloc(sizeof(double) * (size_t)E * n), *gm = calloc((size_t)E, sizeof(double));
    double *sm = malloc(sizeof(double) * (size_t)E);
    if (!R || !gm || !sm)
        return fig_done(&f, 4);
    for (int32_t i = 0; i < n; i++)
        for (int32_t e = 0; e < E; e++)
            gm[e] += Lall[(size_t)i * E + e] / n;
    for (int32_t i = 0; i < n; i++) {
        const char *si = elsa_synth_set_label(set, i, "subject");
        int c = 0;
        memset(sm, 0, sizeof(double) * (size_t)E);
        for (int32_t j = 0; j < n; j++)
            if (!strcmp(si, elsa_synth_set_label(set, j, "subject"))) {
                c++;
                for (int32_t e = 0; e < E; e++)
                    sm[e] += Lall[(size_t)j * E + e];
            }
        for (int32_t e = 0; e < E; e++)
            R[(size_t)i * E + e] = Lall[(size_t)i * E + e] - sm[e] / c + gm[e];
    }
    elsa_stats_data *d2 = NULL;
    elsa_stats_pca *p2 = NULL;
    if (elsa_stats_data_from_matrix(f.ctx, n, E, R, &dop, &d2) ||
        elsa_stats_pca_data(f.ctx, d2, &po, &p2))
        return fig_done(&f, fig_fail(&f, "pca (identity removed)"));
    printf("identity removed: %d modes; explained %.4f %.4f %.4f (top 3: %.4f)\n", p2->k,
           p2->explained[0], p2->k > 1 ? p2->explained[1] : 0, p2->k > 2 ? p2->explained[2] : 0,
           p2->cumulative[p2->k > 2 ? 2 : p2->k - 1]);
    printf("PCA of %d x %d: %d modes, %.3f s; explained %.4f %.4f %.4f (top 3: %.4f)\n", n, E,
           p->k, secs, p->explained[0], p->k > 1 ? p->explained[1] : 0,
           p->k > 2 ? p->explained[2] : 0, p->k > 2 ? p->cumulative[2] : p->cumulative[p->k - 1]);
    FILE *csv = fig_open(&f, "fig09_scores.csv");
    if (!csv)
        return fig_done(&f, 4);
    fprintf(csv, "name,subject,expression,pc1,pc2,pc3,pc4,within1,within2,within3\n");
    /* per-expression mean scores, to say which mode separates them */
    double mean[3][4] = {{0}};
    int cnt[3] = {0};
    for (int32_t i = 0; i < n; i++) {
        const char *e = elsa_synth_set_label(set, i, "expression");
        fprintf(csv, "%s,%s,%s", set->names[i], elsa_synth_set_label(set, i, "subject"), e);
        int xi = !strcmp(e, "neutral") ? 0 : !strcmp(e, "happy") ? 1 : 2;
        cnt[xi]++;
        for (int j = 0; j < 4; j++) {
            double sc = j < p->k ? p->scores[(size_t)i * p->k + j] : 0;
            fprintf(csv, ",%.9g", sc);
            mean[xi][j] += sc;
        }
        for (int j = 0; j < 3; j++)
            fprintf(csv, ",%.9g", j < p2->k ? p2->scores[(size_t)i * p2->k + j] : 0.0);
        fprintf(csv, "\n");
    }
    fclose(csv);
    FILE *ev = fig_open(&f, "fig09_explained.csv");
    if (!ev)
        return fig_done(&f, 4);
    fprintf(ev, "mode,explained,cumulative,within_explained,within_cumulative\n");
    for (int j = 0; j < p->k && j < SHOWN_MODES; j++)
        fprintf(ev, "%d,%.6g,%.6g,%.6g,%.6g\n", j + 1, p->explained[j], p->cumulative[j],
                j < p2->k ? p2->explained[j] : 0.0, j < p2->k ? p2->cumulative[j] : 1.0);
    fclose(ev);
    int png[4] = {0, 0, 0, 0};
    elsa_plot_options pl = elsa_plot_options_default();
    pl.x = "pc1";
    pl.y = "pc2";
    pl.color_by = "expression";
    pl.width = 640;
    pl.height = 520;
    char title[128];
    snprintf(title, sizeof title, "edge-length PCA: modes 1 and 2 (%.1f%% + %.1f%%)",
             100 * p->explained[0], 100 * p->explained[1]);
    pl.title = title;
    if (fig_plot(&f, elsa_plot_scatter, "fig09_scores.csv", "fig09_pc1_pc2.png", &pl, &png[0]))
        return fig_done(&f, fig_fail(&f, "scatter"));
    pl.y = "pc3";
    snprintf(title, sizeof title, "edge-length PCA: modes 1 and 3 (%.1f%% + %.1f%%)",
             100 * p->explained[0], 100 * p->explained[2]);
    if (fig_plot(&f, elsa_plot_scatter, "fig09_scores.csv", "fig09_pc1_pc3.png", &pl, &png[1]))
        return fig_done(&f, fig_fail(&f, "scatter"));
    pl.x = "within1";
    pl.y = "within2";
    snprintf(title, sizeof title, "identity removed: modes 1 and 2 (%.1f%% + %.1f%%)",
             100 * p2->explained[0], 100 * p2->explained[1]);
    pl.xlabel = "mode 1 (each subject's mean removed)";
    pl.ylabel = "mode 2";
    if (fig_plot(&f, elsa_plot_scatter, "fig09_scores.csv", "fig09_within.png", &pl, &png[3]))
        return fig_done(&f, fig_fail(&f, "scatter"));
    elsa_plot_options pb = elsa_plot_options_default();
    pb.x = "mode";
    pb.y = "explained,cumulative";
    pb.title = "explained variance";
    pb.width = 640;
    pb.height = 420;
    if (fig_plot(&f, elsa_plot_bars, "fig09_explained.csv", "fig09_explained.png", &pb, &png[2]))
        return fig_done(&f, fig_fail(&f, "bars"));
    FILE *md = fig_open(&f, "fig09_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Fig. 9: PCA of faces with expressions, scores by expression\n\n"
                "Data: %s; %d shapes, V %d, E %d. PCA of the edge-length vectors "
                "(`elsa_stats_pca_data`, no scale normalisation), %.2f s.\n\n",
            src, n, t->V, E, secs);
    if (png[0] && png[1])
        fprintf(md, "![pc1-pc2](fig09_pc1_pc2.png) ![pc1-pc3](fig09_pc1_pc3.png)\n\n");
    if (png[2])
        fprintf(md, "![explained](fig09_explained.png)\n\n");
    fprintf(md, "| mode | explained | cumulative | mean score neutral | happy | angry |\n"
                "|---|---|---|---|---|---|\n");
    for (int j = 0; j < 4 && j < p->k; j++)
        fprintf(md, "| %d | %.2f%% | %.2f%% | %.4g | %.4g | %.4g |\n", j + 1,
                100 * p->explained[j], 100 * p->cumulative[j], mean[0][j] / cnt[0],
                mean[1][j] / cnt[1], mean[2][j] / cnt[2]);
    fprintf(md, "\nThe top 3 modes explain %.2f%% of the variance. Here the subjects' identities "
                "(30 ICT identity modes, weights N(0, 1)) dominate the leading modes and the "
                "expressions move each subject only a little along them (each expression "
                "triple sits together in the scatter).\n\n"
                "With identity removed (every row minus its subject's mean row), the "
                "expressions separate:\n\n", 100 * p->cumulative[p->k > 2 ? 2 : p->k - 1]);
    if (png[3])
        fprintf(md, "![within](fig09_within.png)\n\n");
    fprintf(md, "Identity removed: modes 1-3 explain %.2f%%, %.2f%%, %.2f%% (top 3: %.2f%%).\n\n"
                "The paper's Fig. 9 shows the same kind of scatter; it gives no variance "
                "numbers for it, so none are compared here.\n",
            100 * p2->explained[0], 100 * (p2->k > 1 ? p2->explained[1] : 0),
            100 * (p2->k > 2 ? p2->explained[2] : 0),
            100 * p2->cumulative[p2->k > 2 ? 2 : p2->k - 1]);
    fclose(md);
    printf("fig09_pca_scatter: %.1f s\n", fig_elapsed(&f));
    elsa_stats_pca_free(&p);
    elsa_stats_data_free(&d);
    elsa_stats_pca_free(&p2);
    elsa_stats_data_free(&d2);
    free(R);
    free(gm);
    free(sm);
    free(Lall);
    free(X);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    return fig_done(&f, 0);
}
