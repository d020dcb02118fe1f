/* Tutorial 01: mesh files into a shape-space store, and back.
 *
 *   tutorial_01 [OUTDIR]      (default .)
 *
 * Writes OUTDIR/01_meshes/ (9 synthetic faces as PLY files), OUTDIR/01_faces.h5 and
 * OUTDIR/01_import.png. */
#include <math.h>

#include "tutorial.h"

int main(int argc, char **argv)
{
    const char *out = tutorial_out_dir(argc, argv);
    elsa_context *ctx = elsa_context_alloc();
    char dir[4096], path[4200], store_path[4200];

    /* Three synthetic people with three expressions each: nine meshes that
     * share one connectivity, written as ordinary mesh files. */
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 3;
    fo.vertices = 1000;
    elsa_synth_set *set = NULL;
    TRY(ctx, elsa_synth_faces(ctx, &fo, &set));
    tutorial_path(dir, sizeof dir, out, "01_meshes");
    mkdir(dir, 0777);
    for (int32_t i = 0; i < set->n; i++)
        TRY(ctx, elsa_synth_write_mesh(ctx, set, i, dir, ELSA_SYNTH_PLY));

    /* Import: the first file defines the template topology; every later
     * file must have exactly its faces (append_mesh refuses anything else). */
    tutorial_path(store_path, sizeof store_path, out, "01_faces.h5");
    elsa_store_options so = elsa_store_options_default();
    so.overwrite = 1;
    elsa_store *s = NULL;
    elsa_topology *t = NULL;
    for (int32_t i = 0; i < set->n; i++) {
        elsa_mesh *m = NULL;
        snprintf(path, sizeof path, "%s/%s.ply", dir, set->names[i]);
        TRY(ctx, elsa_mesh_read(ctx, path, NULL, &m, NULL));
        if (i == 0) {
            TRY(ctx, elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t));
            TRY(ctx, elsa_store_create(ctx, store_path, t, &so, &s));
        }
        TRY(ctx, elsa_store_append_mesh(ctx, s, set->names[i], m, path, 0, NULL));
        TRY(ctx, elsa_store_label_set(ctx, s, "expression", i,
                                      elsa_synth_set_label(set, i, "expression")));
        elsa_mesh_free(&m);
    }
    TRY(ctx, elsa_store_commit(ctx, &s)); /* nothing is at store_path before this */

    /* Read it back: sizes, the label's values, one row of the N x E matrix. */
    TRY(ctx, elsa_store_open(ctx, store_path, ELSA_STORE_READ, NULL, &s));
    const elsa_topology *st = elsa_store_topology(s);
    printf("%s: N %lld shapes, V %d, E %d, F %d (boundary loops %d, genus %d)\n", store_path,
           (long long)elsa_store_N(s), st->V, st->E, st->F, st->n_boundary_loops, st->genus);
    elsa_store_label_values *lv = NULL;
    TRY(ctx, elsa_store_label_values_alloc(ctx, s, "expression", &lv));
    for (int32_t k = 0; k < lv->n; k++)
        printf("  expression=%s: %lld rows\n", lv->value[k], (long long)lv->count[k]);
    elsa_store_label_values_free(&lv);

    int64_t row;
    TRY(ctx, elsa_store_row_index(ctx, s, "s0001_happy", &row));
    double *L = malloc(sizeof(double) * (size_t)st->E), *L0 = malloc(sizeof(double) * (size_t)st->E);
    TRY(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, row, L));
    printf("row %lld (s0001_happy): edge 0 = (%d, %d) has length %.6f\n", (long long)row,
           st->edges[0], st->edges[1], L[0]);
    /* The store keeps exact doubles: the lengths equal those of the file. */
    elsa_mesh *m = NULL;
    snprintf(path, sizeof path, "%s/s0001_happy.ply", dir);
    TRY(ctx, elsa_mesh_read(ctx, path, NULL, &m, NULL));
    elsa_mesh_edge_lengths(st, m->X, L0);
    double diff = 0;
    for (int32_t e = 0; e < st->E; e++)
        diff = fmax(diff, fabs(L[e] - L0[e]));
    printf("max |stored - file| over %d lengths: %g\n", st->E, diff);

    /* Subject 1's three expressions, as stored, in one picture. */
    elsa_mesh *rows[3] = {NULL, NULL, NULL};
    elsa_render_item items[3];
    const char *captions[3] = {"s0001 neutral", "s0001 happy", "s0001 angry"};
    for (int i = 0; i < 3; i++) {
        TRY(ctx, elsa_store_row_mesh(ctx, s, row - 1 + i, &rows[i]));
        items[i] = (elsa_render_item){.mesh = rows[i], .panel = i};
        elsa_render_palette(0, items[i].color);
    }
    elsa_render_options ro = elsa_render_options_default();
    ro.width = 800, ro.height = 300, ro.cols = 3, ro.captions = captions, ro.n_captions = 3;
    tutorial_path(path, sizeof path, out, "01_import.png");
    TRY(ctx, tutorial_picture(ctx, path, items, 3, &ro));

    for (int i = 0; i < 3; i++)
        elsa_mesh_free(&rows[i]);
    elsa_mesh_free(&m);
    free(L);
    free(L0);
    elsa_store_close(&s);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
    return 0;
}
