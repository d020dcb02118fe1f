/* barbells: the paper's Fig. 7 experiment.
 *
 * Four barbells with one connectivity (datasets-synthetic `barbell`): round
 * and box-like ends, short and long bars.  The paper observes that after a
 * rigid alignment (RMS distance of corresponding points) the two long
 * barbells look far more alike than the two short ones -- the long bar
 * dominates the alignment -- while scale-normalised edge-length distances
 * (lengths divided by their sum, the paper's Eq. 12) rate both pairs alike.
 * This program prints both distances (and the full Procrustes distance) for
 * every pair, and the two ratios, whatever they turn out to be.
 *
 * usage: barbells [OUTDIR]   (writes OUTDIR/barbells.csv and barbells.md)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "usage.h"
#include "elsa.h"
#include "synth.h"

static void die(const elsa_context *ctx, const char *what)
{
    fprintf(stderr, "barbells: %s: %s\n", what, elsa_context_message(ctx));
    exit(1);
}

/* ||L1 / sum L1 - L2 / sum L2|| */
static double edge_distance(int32_t E, const double *L1, const double *L2)
{
    double s1 = 0, s2 = 0, d = 0;
    for (int32_t e = 0; e < E; e++) {
        s1 += L1[e];
        s2 += L2[e];
    }
    for (int32_t e = 0; e < E; e++) {
        double x = L1[e] / s1 - L2[e] / s2;
        d += x * x;
    }
    return sqrt(d);
}

static const char usage[] =
    "usage: barbells [OUTDIR (.)]\n"
    "The paper's Fig. 7 experiment: four barbells of one connectivity; rigid-\n"
    "alignment RMS, full Procrustes and scale-normalised edge-length distances\n"
    "for every pair, and the two ratios. Writes barbells.csv and barbells.md.\n";

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    const char *out = argc > 1 ? argv[1] : ".";
    elsa_context *ctx = elsa_context_alloc();
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.vertices = 2500;
    elsa_synth_set *set = NULL;
    if (elsa_synth_barbell(ctx, &so, &set))
        die(ctx, "synth barbell");
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t))
        die(ctx, "topology");
    const int n = set->n;
    double *X = malloc(sizeof(double) * 3 * (size_t)set->V * (size_t)n);
    double *L = malloc(sizeof(double) * (size_t)t->E * (size_t)n);
    for (int i = 0; i < n; i++) {
        if (elsa_synth_set_positions(ctx, set, i, X + (size_t)i * 3 * set->V))
            die(ctx, "positions");
        elsa_mesh_edge_lengths(t, X + (size_t)i * 3 * set->V, L + (size_t)i * t->E);
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/barbells.csv", out);
    FILE *csv = fopen(path, "w");
    if (!csv) {
        perror(path);
        return 4;
    }
    fprintf(csv, "a,b,rms_aligned,procrustes_full,edge_scaled\n");
    printf("barbells (V %d, E %d): distances between every pair\n\n", set->V, t->E);
    printf("%-12s %-12s %14s %16s %16s\n", "a", "b", "aligned RMS", "Procrustes full",
           "edge (scaled)");
    double rms[4][4], edge[4][4], full[4][4];
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            const double *A = X + (size_t)i * 3 * set->V, *B = X + (size_t)j * 3 * set->V;
            double d_rms, d_full;
            if (elsa_procrustes_distance(ctx, ELSA_PROCRUSTES_RMS, 0, set->V, 3, A, B, &d_rms) ||
                elsa_procrustes_distance(ctx, ELSA_PROCRUSTES_FULL, 0, set->V, 3, A, B, &d_full))
                die(ctx, "procrustes");
            double d_edge = edge_distance(t->E, L + (size_t)i * t->E, L + (size_t)j * t->E);
            rms[i][j] = rms[j][i] = d_rms;
            full[i][j] = full[j][i] = d_full;
            edge[i][j] = edge[j][i] = d_edge;
            printf("%-12s %-12s %14.6g %16.6g %16.6g\n", set->names[i], set->names[j], d_rms,
                   d_full, d_edge);
            fprintf(csv, "%s,%s,%.10g,%.10g,%.10g\n", set->names[i], set->names[j], d_rms, d_full,
                    d_edge);
        }
    fclose(csv);
    /* the two pairs of the paper: same bar, different ends */
    int rs = -1, rl = -1, bs = -1, bl = -1;
    for (int i = 0; i < n; i++) {
        if (!strcmp(set->names[i], "round_short")) rs = i;
        if (!strcmp(set->names[i], "round_long")) rl = i;
        if (!strcmp(set->names[i], "box_short")) bs = i;
        if (!strcmp(set->names[i], "box_long")) bl = i;
    }
    if (rs < 0 || rl < 0 || bs < 0 || bl < 0) {
        fprintf(stderr, "barbells: unexpected mesh names\n");
        return 1;
    }
    double r_rms = rms[rl][bl] / rms[rs][bs], r_edge = edge[rl][bl] / edge[rs][bs];
    double r_full = full[rl][bl] / full[rs][bs];
    printf("\n(long round, long box) vs (short round, short box):\n");
    printf("  aligned RMS:                 %.6g vs %.6g  (long/short ratio %.3f)\n", rms[rl][bl],
           rms[rs][bs], r_rms);
    printf("  full Procrustes (scaled):    %.6g vs %.6g  (long/short ratio %.3f)\n", full[rl][bl],
           full[rs][bs], r_full);
    printf("  scale-normalised edge space: %.6g vs %.6g  (long/short ratio %.3f)\n", edge[rl][bl],
           edge[rs][bs], r_edge);
    snprintf(path, sizeof path, "%s/barbells.md", out);
    FILE *md = fopen(path, "w");
    if (md) {
        fprintf(md, "# Fig. 7: barbells\n\nFour barbells of one connectivity (V %d): round and "
                    "box ends, short and long bars.\n\n| pair | aligned RMS | scale-normalised "
                    "edge distance | full Procrustes |\n|---|---|---|---|\n| long round vs long box | %.6g "
                    "| %.6g | %.6g |\n| short round vs short box | %.6g | %.6g | %.6g |\n| ratio "
                    "long/short | %.3f | %.3f | %.3f |\n\nThe paper: under aligned RMS the long pair looks far more similar than "
                    "the short pair; scaled edge-length distances are comparable.  All pairs: "
                    "`barbells.csv`.\n", set->V, rms[rl][bl], edge[rl][bl], full[rl][bl],
                rms[rs][bs], edge[rs][bs], full[rs][bs], r_rms, r_edge, r_full);
        fclose(md);
    }
    free(X);
    free(L);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
    return 0;
}
