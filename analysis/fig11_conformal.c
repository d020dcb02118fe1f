/* fig11_conformal: the paper's Fig. 11 -- conformal maps as morphs.  Spot
 * (../shared/data/spot, or $ELSA_DATA/spot) and a synthetic face closed off
 * by elsa close-holes (rings and a dome at the back) are mapped to the unit
 * sphere (lib/conformal) and morphed through the embedder with lengths
 * exp(k (u_i + u_j)/2) a_ij, k = 0 .. 1.
 *
 * usage: fig11_conformal OUTDIR [STEPS]       (STEPS default 5)
 *
 * Writes into OUTDIR (created if missing):
 *   <name>_frame_<i>.obj, <name>_sphere.obj, <name>_u.txt
 *   fig11_frames.csv     name,frame,k,closure_energy,rms_rel,max_rel,
 *                        rms_rel_edge,flips,bad_faces,converged,seconds
 *   fig11_summary.md     the same as a table, with the sphere's figures
 *   fig11_contact_sheet.png  (when elsa is built with rendering) one row per
 *                        mesh, one column per frame
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "usage.h"
#include "elsa.h"
#include "synth.h"

#define MAX_STEPS 64

typedef struct subject {
    char name[32];
    elsa_mesh *mesh;
    elsa_mesh *frames[MAX_STEPS];
    elsa_conformal_frame fr[MAX_STEPS];
    double seconds[MAX_STEPS];
    elsa_conformal_sphere *sphere;
    int nframes;
    double seconds_sphere;
} subject;

/* buf = dir/name, checked for truncation (then an error). */
static int join(elsa_context *ctx, char *buf, size_t size, const char *dir, const char *name)
{
    int n = snprintf(buf, size, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= size)
        return elsa_error(ctx, ELSA_EUSAGE, "path too long: %s/%s", dir, name);
    return ELSA_OK;
}

static int fail(elsa_context *ctx, const char *what)
{
    fprintf(stderr, "fig11_conformal: %s: %s\n", what, elsa_context_message(ctx));
    return elsa_exit_code(elsa_context_status(ctx));
}

static int run_subject(elsa_context *ctx, subject *s, int steps, const char *dir)
{
    elsa_topology *t = NULL;
    double *L = NULL, *X = NULL;
    elsa_conformal_morph *morph = NULL;
    char path[4200];
    int rc = elsa_topology_alloc(ctx, s->mesh->V, s->mesh->F, s->mesh->faces, &t);
    if (rc)
        return rc;
    L = malloc(sizeof(double) * (size_t)t->E);
    X = malloc(sizeof(double) * 3 * (size_t)t->V);
    if (!L || !X) {
        rc = elsa_error(ctx, ELSA_ENOMEM, "out of memory");
        goto done;
    }
    elsa_mesh_edge_lengths(t, s->mesh->X, L);
    double t0 = elsa_now();
    rc = elsa_conformal_sphere_alloc(ctx, t, L, s->mesh->X, NULL, &s->sphere);
    s->seconds_sphere = elsa_now() - t0;
    if (rc)
        goto done;
    const elsa_conformal_sphere *sp = s->sphere;
    printf("%s: V %d F %d pole %d (%d tried): flatten %d Newton steps, defect %.2g -> %.2g, "
           "%.3f s; sphere: residual %.2g, area/4pi %.15f, inverted %d, %.3f s\n", s->name,
           t->V, t->F, sp->pole, sp->poles_tried, sp->flatten.iterations,
           sp->flatten.defect_initial, sp->flatten.defect, sp->seconds_flatten,
           sp->conformal_residual, sp->spherical_area / (4 * M_PI), sp->inverted_faces,
           s->seconds_sphere);
    elsa_mesh *sm = NULL;
    if ((rc = elsa_mesh_copy(ctx, s->mesh, &sm)))
        goto done;
    memcpy(sm->X, sp->X, sizeof(double) * 3 * (size_t)t->V);
    char file[64];
    snprintf(file, sizeof file, "%.31s_sphere.obj", s->name);
    rc = join(ctx, path, sizeof path, dir, file);
    if (!rc)
        rc = elsa_mesh_write(ctx, path, sm, NULL);
    elsa_mesh_free(&sm);
    if (rc)
        goto done;
    snprintf(file, sizeof file, "%.31s_u.txt", s->name);
    if ((rc = join(ctx, path, sizeof path, dir, file)))
        goto done;
    FILE *fu = fopen(path, "w");
    if (!fu) {
        rc = elsa_error(ctx, ELSA_EIO, "%s: %s", path, strerror(errno));
        goto done;
    }
    for (int32_t i = 0; i < t->V; i++)
        fprintf(fu, "%.17g\n", sp->u[i]);
    fclose(fu);
    rc = elsa_conformal_morph_alloc(ctx, t, s->mesh->X, sp->u, sp->X, NULL, &morph);
    if (rc)
        goto done;
    for (int i = 0; i < steps; i++) {
        double k = (double)i / (steps - 1), tf = elsa_now();
        rc = elsa_conformal_morph_frame(ctx, morph, k, ELSA_CONFORMAL_CLAMP, X, &s->fr[i]);
        s->seconds[i] = elsa_now() - tf;
        if (rc)
            goto done;
        if ((rc = elsa_mesh_copy(ctx, s->mesh, &s->frames[i])))
            goto done;
        memcpy(s->frames[i]->X, X, sizeof(double) * 3 * (size_t)t->V);
        s->nframes = i + 1;
        snprintf(file, sizeof file, "%.31s_frame_%d.obj", s->name, i);
        if ((rc = join(ctx, path, sizeof path, dir, file)) ||
            (rc = elsa_mesh_write(ctx, path, s->frames[i], NULL)))
            goto done;
        const elsa_embed_result *e = &s->fr[i].embed;
        printf("  frame %d k=%.3f: closure %.3g rms_rel %.3g max_rel %.3g flips %d "
               "bad faces %d time %.3f s\n", i, k, e->closure_energy, e->rms_rel, e->max_rel,
               e->flipped, s->fr[i].bad_faces, s->seconds[i]);
    }
done:
    elsa_conformal_morph_free(&morph);
    elsa_topology_free(&t);
    free(L);
    free(X);
    return rc;
}

/* The synthetic face (one neutral subject), closed off at the back. */
static int synthetic_face(elsa_context *ctx, elsa_mesh **out)
{
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 1;
    fo.vertices = 2000;
    fo.expressions = 1u << ELSA_SYNTH_NEUTRAL;
    elsa_synth_set *set = NULL;
    elsa_mesh *open = NULL;
    int rc = elsa_synth_faces(ctx, &fo, &set);
    if (!rc)
        rc = elsa_synth_set_mesh(ctx, set, 0, &open);
    elsa_close_holes_options co = elsa_close_holes_options_default();
    co.rings = 4;
    co.bulge = 0.8;
    elsa_close_holes_report rep;
    if (!rc)
        rc = elsa_conformal_close_holes(ctx, open, &co, out, &rep);
    if (!rc)
        printf("face: closed %d loop of %d vertices: added %d vertices, %d faces\n", rep.loops,
               rep.longest_loop, rep.vertices_added, rep.faces_added);
    elsa_mesh_free(&open);
    elsa_synth_set_free(&set);
    return rc;
}

static const char usage[] =
    "usage: fig11_conformal OUTDIR [STEPS (5)]\n"
    "The paper's Fig. 11: spot and a synthetic face (holes closed) mapped\n"
    "conformally to the sphere and morphed through the embedder in STEPS frames.\n"
    "Writes the frames (OBJ), fig11_frames.csv, fig11_summary.md and a contact\n"
    "sheet into OUTDIR.\n";

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: fig11_conformal OUTDIR [STEPS]\n");
        return 1;
    }
    const char *dir = argv[1];
    int steps = argc > 2 ? atoi(argv[2]) : 5;
    if (steps < 2 || steps > MAX_STEPS) {
        fprintf(stderr, "fig11_conformal: STEPS must be 2..%d\n", MAX_STEPS);
        return 1;
    }
    if (mkdir(dir, 0777) && errno != EEXIST) {
        fprintf(stderr, "fig11_conformal: cannot create %s: %s\n", dir, strerror(errno));
        return 4;
    }
    elsa_context *ctx = elsa_context_alloc();
    subject subj[2];
    memset(subj, 0, sizeof subj);
    int n = 0, code = 0;
    /* spot, when the shared data is there */
    const char *root = getenv("ELSA_DATA");
    char spot[4096];
    snprintf(spot, sizeof spot, "%s/spot/spot.obj", root && *root ? root : "../shared/data");
    struct stat st;
    if (stat(spot, &st) == 0) {
        snprintf(subj[n].name, sizeof subj[n].name, "spot");
        if (elsa_mesh_read(ctx, spot, NULL, &subj[n].mesh, NULL))
            return fail(ctx, spot);
        n++;
    } else
        printf("spot: %s absent (set ELSA_DATA); skipped\n", spot);
    snprintf(subj[n].name, sizeof subj[n].name, "face");
    if (synthetic_face(ctx, &subj[n].mesh))
        return fail(ctx, "synthetic face");
    n++;
    for (int i = 0; i < n; i++)
        if (run_subject(ctx, &subj[i], steps, dir)) {
            code = fail(ctx, subj[i].name);
            elsa_context_clear(ctx);
        }
    /* tables */
    char path[4200];
    if (join(ctx, path, sizeof path, dir, "fig11_frames.csv"))
        return fail(ctx, "output");
    FILE *csv = fopen(path, "w");
    if (join(ctx, path, sizeof path, dir, "fig11_summary.md"))
        return fail(ctx, "output");
    FILE *md = fopen(path, "w");
    if (!csv || !md) {
        fprintf(stderr, "fig11_conformal: cannot write the tables in %s\n", dir);
        return 4;
    }
    fprintf(csv, "name,frame,k,closure_energy,rms_rel,max_rel,rms_rel_edge,flips,bad_faces,"
                 "converged,seconds\n");
    fprintf(md, "# Fig. 11: conformal maps as morphs\n\n"
                "Lengths exp(k (u_i + u_j)/2) a_ij, embedded frame by frame (one embedder, "
                "warm start (1-k) beta_input + k beta_sphere, each frame aligned to the "
                "previous; sides clamped where a triangle inequality fails).\n\n");
    for (int i = 0; i < n; i++) {
        const subject *s = &subj[i];
        if (!s->sphere)
            continue;
        const elsa_conformal_sphere *sp = s->sphere;
        fprintf(md, "## %s (V %d, F %d)\n\nsphere: pole %d, flattening %d Newton steps "
                    "(largest angle defect %.2g -> %.2g), %.3f s in all; conformal residual "
                    "%.2g, radius error %.2g, spherical area / 4 pi = %.15f, inverted faces "
                    "%d\n\n| frame | k | closure energy | rms_rel | max_rel | rms_rel_edge | "
                    "flips | bad faces | time (s) |\n|---|---|---|---|---|---|---|---|---|\n",
                s->name, s->mesh->V, s->mesh->F, sp->pole, sp->flatten.iterations,
                sp->flatten.defect_initial, sp->flatten.defect, s->seconds_sphere,
                sp->conformal_residual, sp->radius_error, sp->spherical_area / (4 * M_PI),
                sp->inverted_faces);
        for (int f = 0; f < s->nframes; f++) {
            const elsa_embed_result *e = &s->fr[f].embed;
            fprintf(csv, "%s,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%d,%.6f\n", s->name, f,
                    s->fr[f].k, e->closure_energy, e->rms_rel, e->max_rel, e->rms_rel_edge,
                    e->flipped, s->fr[f].bad_faces, e->converged, s->seconds[f]);
            fprintf(md, "| %d | %.3f | %.3g | %.3g | %.3g | %.3g | %d | %d | %.3f |\n", f,
                    s->fr[f].k, e->closure_energy, e->rms_rel, e->max_rel, e->rms_rel_edge,
                    e->flipped, s->fr[f].bad_faces, s->seconds[f]);
        }
        fprintf(md, "\n");
    }
    fclose(csv);
    /* the contact sheet: one row per subject, one column per frame */
    if (elsa_render_available()) {
        elsa_render_item items[2 * MAX_STEPS];
        const char *caps[2 * MAX_STEPS];
        char capbuf[2 * MAX_STEPS][48];
        int ni = 0, rows = 0;
        for (int i = 0; i < n; i++) {
            if (!subj[i].nframes)
                continue;
            for (int f = 0; f < subj[i].nframes; f++) {
                memset(&items[ni], 0, sizeof items[ni]);
                items[ni].mesh = subj[i].frames[f];
                items[ni].panel = rows * steps + f;
                elsa_render_palette(i, items[ni].color);
                snprintf(capbuf[rows * steps + f], sizeof capbuf[0], "%.20s k=%.2f",
                         subj[i].name, subj[i].fr[f].k);
                ni++;
            }
            for (int f = subj[i].nframes; f < steps; f++)
                capbuf[rows * steps + f][0] = '\0';
            rows++;
        }
        for (int c = 0; c < rows * steps; c++)
            caps[c] = capbuf[c];
        elsa_render_options ro = elsa_render_options_default();
        ro.cols = steps;
        ro.rows = rows;
        ro.panel_width = ro.panel_height = 300;
        ro.fit = ELSA_RENDER_FIT_PANEL;
        ro.captions = caps;
        ro.n_captions = rows * steps;
        elsa_render_image *img = NULL;
        if (rows && (join(ctx, path, sizeof path, dir, "fig11_contact_sheet.png") ||
                     elsa_render_sheet(ctx, items, ni, &ro, &img) ||
                     elsa_render_png_write(ctx, path, img))) {
            code = fail(ctx, "contact sheet");
        } else if (rows) {
            printf("contact sheet: %s\n", path);
            fprintf(md, "![contact sheet](fig11_contact_sheet.png)\n");
        }
        elsa_render_image_free(&img);
    } else
        printf("contact sheet: elsa was built without rendering; skipped\n");
    fclose(md);
    for (int i = 0; i < n; i++) {
        for (int f = 0; f < subj[i].nframes; f++)
            elsa_mesh_free(&subj[i].frames[f]);
        elsa_conformal_sphere_free(&subj[i].sphere);
        elsa_mesh_free(&subj[i].mesh);
    }
    elsa_context_free(&ctx);
    return code;
}
