/* fig01_icosahedra: the paper's Fig. 1 -- edge lengths do not determine a
 * closed mesh globally.  The regular icosahedron and the same with vertex 0
 * pushed in (reflected through the plane of its five neighbours; elsa synth
 * icosahedron) have identical edge lengths.  Embedding those common lengths
 * from each one's own bending angles gives each one back.
 *
 * usage: fig01_icosahedra OUTDIR
 *
 * Writes into OUTDIR:
 *   fig01_icosahedra.png   inputs (top row) and the two embeddings of the
 *                          same lengths (bottom row), one camera
 *   fig01_icosahedra.csv   shape,start,volume,rms_to_start,rms_to_other,
 *                          max_rel,closure_energy,iterations,seconds
 *   fig01_summary.md
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "figutil.h"
#include "synth.h"

static const char about[] =
    "The paper's Fig. 1: the regular icosahedron and the same with one vertex\n"
    "pushed in share their edge lengths; each is embedded back from its own\n"
    "bending angles. Writes fig01_icosahedra.png/.csv and fig01_summary.md.\n";

int main(int argc, char **argv)
{
    fig f;
    int code = fig_init(&f, "fig01_icosahedra", about, argc, argv);
    if (code)
        return code;
    elsa_synth_set *set = NULL;
    elsa_mesh *in[2] = {NULL, NULL}, *out[2] = {NULL, NULL};
    elsa_topology *t = NULL;
    if (elsa_synth_icosahedron(f.ctx, &set) || elsa_synth_set_mesh(f.ctx, set, 0, &in[0]) ||
        elsa_synth_set_mesh(f.ctx, set, 1, &in[1]) ||
        elsa_topology_alloc(f.ctx, in[0]->V, in[0]->F, in[0]->faces, &t))
        return fig_done(&f, fig_fail(&f, "icosahedra"));
    const int32_t V = t->V, E = t->E;
    double *L[2], *beta[2], X[4][36];
    for (int k = 0; k < 2; k++) {
        L[k] = malloc(sizeof(double) * (size_t)E);
        beta[k] = malloc(sizeof(double) * (size_t)E);
        elsa_mesh_edge_lengths(t, in[k]->X, L[k]);
        elsa_mesh_bending_angles(t, in[k]->X, beta[k]);
    }
    double dl = 0, db = 0;
    int changed = 0, flipped_sign = 0;
    for (int32_t e = 0; e < E; e++) {
        dl = fmax(dl, fabs(L[0][e] - L[1][e]));
        db = fmax(db, fabs(beta[0][e] - beta[1][e]));
        changed += fabs(beta[0][e] - beta[1][e]) > 1e-9;
        flipped_sign += beta[0][e] * beta[1][e] < 0;
    }
    printf("icosahedra: V %d E %d; largest length difference %.3g, largest bending-angle "
           "difference %.4f rad\n", V, E, dl, db);
    /* four runs: the common lengths L[0] from input k's own angles, exactly
     * (run 2k) and with every angle perturbed by up to +-PERTURB rad (run
     * 2k+1, seeded), each aligned to input k */
    const char *names[2] = {"regular", "pushed"};
    enum { RUNS = 4 };
    const double PERTURB = 0.25;
    elsa_embed_result res[RUNS];
    double vol_in[2], vol_out[RUNS], rms_own[RUNS], rms_other[RUNS];
    FILE *csv = fig_open(&f, "fig01_icosahedra.csv");
    if (!csv)
        return fig_done(&f, 4);
    fprintf(csv, "shape,start,volume,rms_to_start,rms_to_other,max_rel,closure_energy,"
                 "closure_initial,iterations,seconds\n");
    elsa_rng rng;
    elsa_rng_seed(&rng, 2385);
    double *b = malloc(sizeof(double) * (size_t)E);
    for (int r = 0; r < RUNS; r++) {
        int k = r / 2;
        for (int32_t e = 0; e < E; e++)
            b[e] = beta[k][e] + (r % 2 ? PERTURB * (2 * elsa_rng_uniform(&rng) - 1) : 0);
        int rc = elsa_embed(f.ctx, t, L[0], b, in[k]->X, NULL, X[r], &res[r]);
        if (rc)
            return fig_done(&f, fig_fail(&f, names[k]));
        vol_in[k] = elsa_mesh_volume(t, in[k]->X);
        vol_out[r] = elsa_mesh_volume(t, X[r]);
        double a = 0, o = 0;
        double Y[36];
        memcpy(Y, X[r], sizeof Y);
        for (int32_t i = 0; i < 3 * V; i++)
            a += (X[r][i] - in[k]->X[i]) * (X[r][i] - in[k]->X[i]);
        rms_own[r] = sqrt(a / V);
        /* distance to the other input after the best rigid motion */
        if (elsa_rigid_align(f.ctx, V, Y, in[1 - k]->X, &o))
            return fig_done(&f, fig_fail(&f, "align"));
        rms_other[r] = o;
        printf("%s angles%s -> volume %.6f (input %.6f), RMS to %s %.2g, to the other %.4f, "
               "max_rel %.2g, closure %.2g -> %.2g, %d iterations, %.4f s\n", names[k],
               r % 2 ? " + noise" : "", vol_out[r], vol_in[k], names[k], rms_own[r],
               rms_other[r], res[r].max_rel, res[r].dihedral.energy_initial,
               res[r].closure_energy, res[r].dihedral.iterations, res[r].seconds_total);
        fprintf(csv, "%s,%s_angles%s,%.12g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.6f\n", names[k],
                names[k], r % 2 ? "_perturbed" : "", vol_out[r], rms_own[r], rms_other[r],
                res[r].max_rel, res[r].closure_energy, res[r].dihedral.energy_initial,
                res[r].dihedral.iterations, res[r].seconds_total);
    }
    free(b);
    fclose(csv);
    out[0] = fig_mesh(t, X[1]);
    out[1] = fig_mesh(t, X[3]);
    /* the sheet: inputs on top, embeddings below, one camera */
    elsa_render_item items[4] = {fig_item(in[0], 0, 0), fig_item(in[1], 1, 1),
                                 fig_item(out[0], 2, 0), fig_item(out[1], 3, 1)};
    const char *caps[4] = {"regular (input)", "pushed (input)",
                           "regular's angles + noise", "pushed's angles + noise"};
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = 2;
    ro.rows = 2;
    ro.panel_width = ro.panel_height = 360;
    ro.flat = 1;
    /* from above the pole (vertex 0 at +z): the dent faces the camera */
    ro.view[0] = 0.35;
    ro.view[1] = -0.75;
    ro.view[2] = 1.0;
    ro.up[0] = 0;
    ro.up[1] = 0;
    ro.up[2] = 1;
    ro.captions = caps;
    ro.n_captions = 4;
    int png = 0;
    if (fig_sheet(&f, "fig01_icosahedra.png", items, 4, &ro, &png))
        return fig_done(&f, fig_fail(&f, "contact sheet"));
    FILE *md = fig_open(&f, "fig01_summary.md");
    if (!md)
        return fig_done(&f, 4);
    fprintf(md, "# Fig. 1: two icosahedra with the same edge lengths\n\n"
                "`elsa synth icosahedron`: the regular icosahedron (circumradius 1) and the "
                "same with vertex 0 reflected through the plane of its five neighbours. "
                "V %d, E %d. Largest difference of their edge lengths: %.2g; of their bending "
                "angles: %.3f rad; %d of the %d bending angles differ, %d of them change "
                "sign.\n\n", V, E, dl, db, changed, E, flipped_sign);
    if (png)
        fprintf(md, "![fig01](fig01_icosahedra.png)\n\n");
    fprintf(md, "Both rows use one camera. Bottom: the regular icosahedron's lengths embedded "
                "(elsa_embed) from the regular one's bending angles and from the pushed one's, "
                "each angle perturbed by a seeded uniform offset of up to %.2f rad. The table "
                "also has the unperturbed starts.\n\n"
                "| start angles | volume out | volume of that input | RMS to that input | "
                "RMS to the other input | max_rel | closure energy (start -> end) | "
                "iterations | time (s) |\n|---|---|---|---|---|---|---|---|---|\n", PERTURB);
    for (int r = 0; r < RUNS; r++)
        fprintf(md, "| %s%s | %.6f | %.6f | %.2g | %.4f | %.2g | %.2g -> %.2g | %d | %.4f |\n",
                names[r / 2], r % 2 ? " + noise" : "", vol_out[r], vol_in[r / 2], rms_own[r],
                rms_other[r], res[r].max_rel, res[r].dihedral.energy_initial,
                res[r].closure_energy, res[r].dihedral.iterations, res[r].seconds_total);
    fprintf(md, "\nThe paper shows the same pair (Fig. 1) to make the point that lengths fix a "
                "closed mesh only locally; it gives no numbers. Each start lands on its own "
                "realisation: the solution is the one nearest the initial bending angles.\n");
    fclose(md);
    printf("fig01_icosahedra: %.2f s\n", fig_elapsed(&f));
    for (int k = 0; k < 2; k++) {
        elsa_mesh_free(&in[k]);
        elsa_mesh_free(&out[k]);
        free(L[k]);
        free(beta[k]);
    }
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    return fig_done(&f, 0);
}
