/* elsa conformal: the discrete conformal map of a genus-0 mesh to the sphere
 * and its morph through the embedder; elsa close-holes: closing a mesh's
 * boundary loops (lib/conformal). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *conformal_help =
    "usage: elsa conformal MESH [options]\n\n"
    "Discrete conformal factors u (one per vertex) that map the closed genus-0 MESH\n"
    "to a mesh inscribed in the unit sphere: b_ij = exp((u_i + u_j)/2) a_ij\n"
    "(Springborn, Schroeder & Pinkall 2008: a convex energy minimised by Newton's\n"
    "method; one vertex is sent to the pole, the rest flattened, lifted by inverse\n"
    "stereographic projection and Moebius-centred).  Optionally the conformal\n"
    "morph: frames with lengths exp(k (u_i + u_j)/2) a_ij for k = 0 .. 1, each\n"
    "embedded by the embedder (one analysis; each frame aligned to the previous), with a\n"
    "quality line per frame (closure energy, rms_rel, max_rel, flips, time).\n\n"
    "options:\n"
    "  -o, --output PATTERN  write the morph frames, PATTERN with one %d (or %0Nd,\n"
    "                        N 1..9)\n"
    "                        for the frame number 0 .. steps-1, e.g. morph_%d.obj\n"
    "      --steps N         frames of the morph, N >= 2 (default 5: k = 0, 1/4, .. 1)\n"
    "      --factors FILE    write u as text, one value per vertex per line\n"
    "      --sphere FILE     write the spherical mesh (OBJ, OFF or PLY)\n"
    "      --refuse          refuse a frame whose lengths violate a triangle\n"
    "                        inequality, naming the face and by how much (default)\n"
    "      --clamp           shorten the offending sides instead, and say how much\n"
    "      --pole V          the vertex sent to the pole (default: highest degree)\n"
    "      --tol X           stop at a largest angle defect of X radians (1e-10)\n"
    "      --warm MODE       each frame's initial bending angles: 'blend' (default):\n"
    "                        (1-k) input's + k sphere's, on the circle; 'previous':\n"
    "                        the previous frame's (fine meshes may then drift into\n"
    "                        a crumpled, isometric but non-spherical last frame)\n"
    "  -t, --triangulate     split polygons of MESH into fans\n"
    "      --json            machine-readable summary on stdout (text to stderr)\n"
    "      --progress        a line per step on stderr with the elapsed time\n"
    "                        (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet           no text report, no progress\n"
    "  -h, --help            this text\n\n"
    "exit status: 0 ok, 1 usage, 2 MESH is not a closed genus-0 manifold or a frame\n"
    "violates a triangle inequality under --refuse, 3 numerical failure (no\n"
    "convergence, or no flip-free conformal map exists), 4 I/O failure.\n";

static const char *close_holes_help =
    "usage: elsa close-holes MESH -o CLOSED [options]\n\n"
    "Closes every boundary loop of MESH with a fan from a new vertex at the loop's\n"
    "centroid (after --rings rings of interpolated vertices, optionally domed by\n"
    "--bulge), oriented consistently with the mesh, and writes the closed mesh.\n"
    "The first V vertices and F faces are MESH's own.  Reports what it added.\n\n"
    "options:\n"
    "  -o, --output FILE   the closed mesh (OBJ, OFF, PLY)\n"
    "      --rings N       rings of new vertices per hole before the fan (default 0)\n"
    "      --bulge H       dome height in units of the hole's mean radius, along its\n"
    "                      outward normal; -10..10 (default 0: flat; 1: a dome as\n"
    "                      high as the hole's radius; at 10 the rim slope is 87\n"
    "                      degrees and the new faces are slivers)\n"
    "  -t, --triangulate   split polygons of MESH into fans\n"
    "      --json          machine-readable report on stdout\n"
    "  -q, --quiet         no text report\n"
    "  -h, --help          this text\n\n"
    "The new geometry is checked: a new vertex with a non-finite coordinate or one\n"
    "beyond the float range mesh files are read with (3.4e38), or a new face with a\n"
    "zero-length edge or zero area (a flat hole whose centroid is one of its\n"
    "vertices or lies on the line of a side: try --bulge), is refused and nothing\n"
    "is written.\n\n"
    "exit status: 0 ok, 1 usage, 2 MESH is not a manifold or its fill is\n"
    "degenerate, 4 I/O failure.\n";

/* The factors u as text, one per line, written atomically (cli_out). */
static int write_factors(elsa_context *ctx, const char *path, int32_t V, const double *u)
{
    cli_out o;
    memset(&o, 0, sizeof o);
    int rc = cli_out_open(ctx, path, &o);
    if (rc)
        return rc;
    for (int32_t i = 0; i < V; i++)
        fprintf(o.f, "%.17g\n", u[i]);
    rc = cli_out_commit(ctx, &o);
    cli_out_abort(&o);
    return rc;
}

static int parse_int(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

typedef struct frame_row {
    double k, closure, rms_rel, max_rel, seconds, clamp_max_rel;
    int32_t flips, bad_faces, clamped;
    int converged;
} frame_row;

int elsa_cmd_conformal(int argc, char **argv)
{
    enum { O_STEPS = 256, O_FACTORS, O_SPHERE, O_REFUSE, O_CLAMP, O_POLE, O_TOL, O_JSON, O_WARM };
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},  {"steps", required_argument, NULL, O_STEPS},
        {"factors", required_argument, NULL, O_FACTORS},
        {"sphere", required_argument, NULL, O_SPHERE}, {"refuse", no_argument, NULL, O_REFUSE},
        {"clamp", no_argument, NULL, O_CLAMP},     {"pole", required_argument, NULL, O_POLE},
        {"tol", required_argument, NULL, O_TOL},   {"triangulate", no_argument, NULL, 't'},
        {"warm", required_argument, NULL, O_WARM},
        {"json", no_argument, NULL, O_JSON},       {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},          {NULL, 0, NULL, 0}};
    const char *out = NULL, *factors = NULL, *sphere_path = NULL;
    long steps = 5, pole = -1;
    int json = 0, quiet = 0, violation = ELSA_CONFORMAL_REFUSE, c, modes = 0, blend = 1;
    double tol = 1e-10;
    elsa_read_options ro = elsa_read_options_default();
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:tqh", longopts)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case O_STEPS:
            if (parse_int(optarg, 2, 100000, &steps))
                return cli_usage_error("conformal", "--steps '%s': need an integer >= 2",
                                       optarg);
            break;
        case O_FACTORS: factors = optarg; break;
        case O_SPHERE: sphere_path = optarg; break;
        case O_REFUSE: violation = ELSA_CONFORMAL_REFUSE; modes |= 1; break;
        case O_CLAMP: violation = ELSA_CONFORMAL_CLAMP; modes |= 2; break;
        case O_POLE:
            if (parse_int(optarg, 0, INT32_MAX, &pole))
                return cli_usage_error("conformal", "--pole '%s': need a vertex id >= 0",
                                       optarg);
            break;
        case O_TOL:
            if (parse_double(optarg, &tol) || !(tol > 0))
                return cli_usage_error("conformal", "--tol '%s': need a positive number",
                                       optarg);
            break;
        case O_WARM:
            if (!strcmp(optarg, "blend") || !strcmp(optarg, "previous"))
                blend = !strcmp(optarg, "blend");
            else
                return cli_usage_error("conformal", "--warm '%s': 'blend' or 'previous'",
                                       optarg);
            break;
        case 't': ro.triangulate = 1; break;
        case O_JSON: json = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(conformal_help, stdout); return CLI_OK;
        default: return cli_unknown_option("conformal");
        }
    }
    if (modes == 3)
        return cli_usage_error("conformal", "--clamp and --refuse exclude each other");
    if (argc - optind != 1)
        return cli_usage_error("conformal", argc - optind < 1 ? "no mesh given"
                                                              : "one mesh at a time");
    if (out && cli_pattern_kind(out) != 1)
        return cli_usage_error("conformal", "-o '%s': the pattern needs exactly one %%d "
                               "(or %%0Nd, N 1..9) for the frame number", out);
    if (out) {
        char probe[8300];
        cli_pattern_name(probe, sizeof probe, out, 0);
        if (!elsa_mesh_file_supported(probe))
            return cli_usage_error("conformal", "-o '%s': not a mesh file name (.obj, .off, "
                                   ".ply)", out);
    }
    if (sphere_path && !elsa_mesh_file_supported(sphere_path))
        return cli_usage_error("conformal", "--sphere '%s': not a mesh file name", sphere_path);
    const char *path = argv[optind];
    const char *outs[3] = {out, factors, sphere_path};
    int checked = cli_check_files("conformal", &path, 1, outs, 3, (int)steps);
    if (checked)
        return checked;
    FILE *txt = json ? stderr : stdout;
    if (quiet)
        txt = NULL;

    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = NULL, *frame_mesh = NULL;
    elsa_topology *t = NULL;
    elsa_conformal_sphere *sph = NULL;
    elsa_conformal_morph *morph = NULL;
    double *L = NULL, *X = NULL;
    frame_row *rows = NULL;
    int code = CLI_OK, nframes = 0;
    char fail_msg[1200] = "";
    if (!ctx)
        return cli_error("conformal", CLI_IO, "out of memory");
    double t0 = elsa_now();
    int rc = elsa_mesh_read(ctx, path, &ro, &m, NULL);
    if (!rc && (rc = elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t)))
        elsa_error_prefix(ctx, "%s: ", path);
    if (rc) {
        code = cli_fail("conformal", ctx);
        goto done;
    }
    if (pole >= t->V) {
        code = cli_usage_error("conformal", "--pole %ld: out of range 0..%d", pole, t->V - 1);
        goto done;
    }
    L = malloc(sizeof(double) * (size_t)t->E);
    if (!L) {
        code = cli_error("conformal", CLI_IO, "out of memory");
        goto done;
    }
    elsa_mesh_edge_lengths(t, m->X, L);
    elsa_conformal_options co = elsa_conformal_options_default();
    co.pole = (int32_t)pole;
    co.defect_tol = tol;
    cli_progress prog;
    cli_progress_start(&prog, "conformal", 1 + (out ? steps : 0), quiet);
    cli_progress_note(&prog, 0, "conformal factors to the sphere");
    rc = elsa_conformal_sphere_alloc(ctx, t, L, m->X, &co, &sph);
    if (rc) {
        elsa_error_prefix(ctx, "%s: ", path);
        code = cli_fail("conformal", ctx);
        goto done;
    }
    const elsa_conformal_report *fr = &sph->flatten;
    if (txt) {
        fprintf(txt, "%s: V %d  E %d  F %d, pole %d (degree %d)\n", path, t->V, t->E, t->F,
                sph->pole, elsa_topology_degree(t, sph->pole));
        fprintf(txt, "flatten: %d free vertices, %d Newton step%s (%d halving%s), largest angle "
                "defect %.3g -> %.3g, %.3f s\n", fr->free_vertices, fr->iterations,
                fr->iterations == 1 ? "" : "s", fr->halvings, fr->halvings == 1 ? "" : "s", fr->defect_initial, fr->defect, sph->seconds_flatten);
        fprintf(txt, "sphere: centring %d iteration%s |centroid| %.2g, radius error %.2g, "
                "conformal residual %.2g, spherical area / 4pi %.15f, inverted faces %d, "
                "%.3f s\n", sph->centring_iterations, sph->centring_iterations == 1 ? "" : "s", sph->centroid_norm, sph->radius_error,
                sph->conformal_residual, sph->spherical_area / (4 * M_PI), sph->inverted_faces,
                sph->seconds_total);
        double umin = INFINITY, umax = -INFINITY;
        for (int32_t i = 0; i < t->V; i++) {
            umin = fmin(umin, sph->u[i]);
            umax = fmax(umax, sph->u[i]);
        }
        fprintf(txt, "factors: u in [%.6g, %.6g]\n", umin, umax);
    }
    if (factors && (rc = write_factors(ctx, factors, t->V, sph->u))) {
        code = cli_fail("conformal", ctx);
        goto done;
    }
    if (sphere_path || out) {
        rc = elsa_mesh_copy(ctx, m, &frame_mesh);
        if (rc) {
            code = cli_fail("conformal", ctx);
            goto done;
        }
    }
    if (sphere_path) {
        memcpy(frame_mesh->X, sph->X, sizeof(double) * 3 * (size_t)t->V);
        if ((rc = elsa_mesh_write(ctx, sphere_path, frame_mesh, NULL))) {
            code = cli_fail("conformal", ctx);
            goto done;
        }
    }
    if (out) {
        rows = calloc((size_t)steps, sizeof *rows);
        X = malloc(sizeof(double) * 3 * (size_t)t->V);
        if (!rows || !X) {
            code = cli_error("conformal", CLI_IO, "out of memory");
            goto done;
        }
        rc = elsa_conformal_morph_alloc(ctx, t, m->X, sph->u, blend ? sph->X : NULL, NULL, &morph);
        if (rc) {
            code = cli_fail("conformal", ctx);
            goto done;
        }
        for (int i = 0; i < steps; i++) {
            double k = (double)i / (double)(steps - 1);
            elsa_conformal_frame f;
            double tf = elsa_now();
            cli_progress_note(&prog, 1 + i, "morph frame %d of %ld", i + 1, steps);
            rc = elsa_conformal_morph_frame(ctx, morph, k, violation, X, &f);
            if (rc) {
                snprintf(fail_msg, sizeof fail_msg, "frame %d of %ld: %s", i, steps,
                         elsa_context_message(ctx));
                code = cli_error("conformal", elsa_exit_code(rc), "%s", fail_msg);
                break;
            }
            frame_row *r = &rows[nframes++];
            r->k = k;
            r->closure = f.embed.closure_energy;
            r->rms_rel = f.embed.rms_rel;
            r->max_rel = f.embed.max_rel;
            r->flips = f.embed.flipped;
            r->seconds = elsa_now() - tf;
            r->converged = f.embed.converged;
            r->bad_faces = f.bad_faces;
            r->clamped = f.clamped_edges;
            r->clamp_max_rel = f.clamp_max_rel;
            char fpath[8300];
            cli_pattern_name(fpath, sizeof fpath, out, i);
            memcpy(frame_mesh->X, X, sizeof(double) * 3 * (size_t)t->V);
            if ((rc = elsa_mesh_write(ctx, fpath, frame_mesh, NULL))) {
                code = cli_fail("conformal", ctx);
                break;
            }
            if (txt) {
                fprintf(txt, "frame %d k=%.4f: closure %.3g rms_rel %.3g max_rel %.3g flips %d "
                        "time %.3f s%s -> %s\n", i, k, r->closure, r->rms_rel, r->max_rel,
                        r->flips, r->seconds, r->converged ? "" : " (dihedral not converged)",
                        fpath);
                if (r->clamped)
                    fprintf(txt, "  clamped: %d face%s violated a triangle inequality; %d edge%s "
                            "shortened, by up to %.3g%%\n", r->bad_faces,
                            r->bad_faces == 1 ? "" : "s", r->clamped, r->clamped == 1 ? "" : "s",
                            100 * r->clamp_max_rel);
            }
        }
    }
    if (!code) {
        cli_progress_step(&prog, prog.total);
        cli_progress_end(&prog);
    }
    if (json) {
        printf("{\n  \"file\": ");
        cli_json_string(stdout, path);
        printf(",\n  \"V\": %d, \"E\": %d, \"F\": %d, \"pole\": %d,\n", t->V, t->E, t->F,
               sph->pole);
        printf("  \"flatten\": {\"free_vertices\": %d, \"iterations\": %d, \"halvings\": %d, "
               "\"factorizations\": %d, \"defect_initial\": %.17g, \"defect\": %.17g, "
               "\"energy\": %.17g, \"converged\": %s, \"seconds\": %.6f},\n",
               fr->free_vertices, fr->iterations, fr->halvings, fr->factorizations,
               fr->defect_initial, fr->defect, fr->energy, fr->converged ? "true" : "false",
               sph->seconds_flatten);
        printf("  \"sphere\": {\"centring_iterations\": %d, \"centroid_norm\": %.17g, "
               "\"radius_error\": %.17g, \"conformal_residual\": %.17g, \"spherical_area\": "
               "%.17g, \"inverted_faces\": %d, \"seconds\": %.6f},\n", sph->centring_iterations,
               sph->centroid_norm, sph->radius_error, sph->conformal_residual,
               sph->spherical_area, sph->inverted_faces, sph->seconds_total);
        printf("  \"frames\": [");
        for (int i = 0; i < nframes; i++) {
            const frame_row *r = &rows[i];
            printf("%s\n    {\"k\": %.17g, \"closure_energy\": %.17g, \"rms_rel\": %.17g, "
                   "\"max_rel\": %.17g, \"flips\": %d, \"converged\": %s, \"bad_faces\": %d, "
                   "\"clamped_edges\": %d, \"clamp_max_rel\": %.17g, \"seconds\": %.6f}",
                   i ? "," : "", r->k, r->closure, r->rms_rel, r->max_rel, r->flips,
                   r->converged ? "true" : "false", r->bad_faces, r->clamped, r->clamp_max_rel,
                   r->seconds);
        }
        printf("%s],\n  \"error\": ", nframes ? "\n  " : "");
        if (*fail_msg)
            cli_json_string(stdout, fail_msg);
        else
            printf("null");
        printf(",\n  \"seconds\": %.6f\n}\n", elsa_now() - t0);
    }
done:
    elsa_conformal_morph_free(&morph);
    elsa_conformal_sphere_free(&sph);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_mesh_free(&frame_mesh);
    free(L);
    free(X);
    free(rows);
    elsa_context_free(&ctx);
    return code;
}

int elsa_cmd_close_holes(int argc, char **argv)
{
    enum { O_RINGS = 256, O_BULGE, O_JSON };
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, {"rings", required_argument, NULL, O_RINGS},
        {"bulge", required_argument, NULL, O_BULGE}, {"triangulate", no_argument, NULL, 't'},
        {"json", no_argument, NULL, O_JSON},      {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},         {NULL, 0, NULL, 0}};
    const char *out = NULL;
    int json = 0, quiet = 0, c;
    long rings = 0;
    elsa_close_holes_options o = elsa_close_holes_options_default();
    elsa_read_options ro = elsa_read_options_default();
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:tqh", longopts)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case O_RINGS:
            if (parse_int(optarg, 0, 1000, &rings))
                return cli_usage_error("close-holes", "--rings '%s': need an integer in "
                                       "0..1000", optarg);
            o.rings = (int32_t)rings;
            break;
        case O_BULGE:
            if (parse_double(optarg, &o.bulge) || fabs(o.bulge) > ELSA_CLOSE_HOLES_MAX_BULGE)
                return cli_usage_error("close-holes", "--bulge '%s': need a number in -%g..%g",
                                       optarg, ELSA_CLOSE_HOLES_MAX_BULGE,
                                       ELSA_CLOSE_HOLES_MAX_BULGE);
            break;
        case 't': ro.triangulate = 1; break;
        case O_JSON: json = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(close_holes_help, stdout); return CLI_OK;
        default: return cli_unknown_option("close-holes");
        }
    }
    if (argc - optind != 1)
        return cli_usage_error("close-holes", argc - optind < 1 ? "no mesh given"
                                                                : "one mesh at a time");
    if (!out)
        return cli_usage_error("close-holes", "no output given (-o CLOSED)");
    if (!elsa_mesh_file_supported(out))
        return cli_usage_error("close-holes", "-o '%s': not a mesh file name", out);
    const char *path = argv[optind];
    int checked = cli_check_outputs("close-holes", &path, 1, &out, 1);
    if (checked)
        return checked;
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("close-holes", CLI_IO, "out of memory");
    elsa_mesh *m = NULL, *r = NULL;
    elsa_close_holes_report rep;
    int code = CLI_OK;
    int rc = elsa_mesh_read(ctx, path, &ro, &m, NULL);
    if (!rc && (rc = elsa_conformal_close_holes(ctx, m, &o, &r, &rep)))
        elsa_error_prefix(ctx, "%s: ", path);
    if (!rc)
        rc = elsa_mesh_write(ctx, out, r, NULL);
    if (rc) {
        code = cli_fail("close-holes", ctx);
    } else if (json) {
        printf("{\"file\": ");
        cli_json_string(stdout, path);
        printf(", \"output\": ");
        cli_json_string(stdout, out);
        printf(", \"loops\": %d, \"longest_loop\": %d, \"vertices_added\": %d, "
               "\"faces_added\": %d, \"V\": %d, \"F\": %d}\n", rep.loops, rep.longest_loop,
               rep.vertices_added, rep.faces_added, r->V, r->F);
    } else if (!quiet) {
        if (rep.loops == 0)
            printf("%s: already closed; copied unchanged to %s\n", path, out);
        else
            printf("%s: closed %d boundary loop%s (longest %d vertices): added %d vert%s "
                   "and %d faces; %s has V %d F %d\n", path, rep.loops,
                   rep.loops == 1 ? "" : "s", rep.longest_loop, rep.vertices_added,
                   rep.vertices_added == 1 ? "ex" : "ices", rep.faces_added, out, r->V, r->F);
    }
    elsa_mesh_free(&m);
    elsa_mesh_free(&r);
    elsa_context_free(&ctx);
    return code;
}
