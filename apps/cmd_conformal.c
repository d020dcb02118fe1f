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

typedef struct conformal_args {
    const char *path, *out, *factors, *sphere;
    long steps, pole;
    int json, quiet, violation, blend;
    double tol;
    elsa_mesh_file_read_options ro;
} conformal_args;

/* Parses argv into a: CLI_OK, -1 after --help, or the exit code of a usage
 * error (printed). */
static int conformal_parse(int argc, char **argv, conformal_args *a)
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
    int c, modes = 0;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:tqh", longopts)) != -1) {
        switch (c) {
        case 'o': a->out = optarg; break;
        case O_STEPS:
            if (parse_int(optarg, 2, 100000, &a->steps))
                return cli_usage_error("conformal", "--steps '%s': need an integer >= 2",
                                       optarg);
            break;
        case O_FACTORS: a->factors = optarg; break;
        case O_SPHERE: a->sphere = optarg; break;
        case O_REFUSE: a->violation = ELSA_CONFORMAL_REFUSE; modes |= 1; break;
        case O_CLAMP: a->violation = ELSA_CONFORMAL_CLAMP; modes |= 2; break;
        case O_POLE:
            if (parse_int(optarg, 0, INT32_MAX, &a->pole))
                return cli_usage_error("conformal", "--pole '%s': need a vertex id >= 0",
                                       optarg);
            break;
        case O_TOL:
            if (parse_double(optarg, &a->tol) || !(a->tol > 0))
                return cli_usage_error("conformal", "--tol '%s': need a positive number",
                                       optarg);
            break;
        case O_WARM:
            if (strcmp(optarg, "blend") && strcmp(optarg, "previous"))
                return cli_usage_error("conformal", "--warm '%s': 'blend' or 'previous'",
                                       optarg);
            a->blend = !strcmp(optarg, "blend");
            break;
        case 't': a->ro.triangulate = 1; break;
        case O_JSON: a->json = 1; break;
        case 'q': a->quiet = 1; break;
        case 'h': fputs(conformal_help, stdout); return -1;
        default: return cli_unknown_option("conformal");
        }
    }
    if (modes == 3)
        return cli_usage_error("conformal", "--clamp and --refuse exclude each other");
    if (argc - optind != 1)
        return cli_usage_error("conformal", argc - optind < 1 ? "no mesh given"
                                                              : "one mesh at a time");
    a->path = argv[optind];
    return CLI_OK;
}

/* The output names and the files, before any work. */
static int conformal_check(conformal_args *a)
{
    if (a->out && cli_pattern_kind(a->out) != 1)
        return cli_usage_error("conformal", "-o '%s': the pattern needs exactly one %%d "
                               "(or %%0Nd, N 1..9) for the frame number", a->out);
    if (a->out) {
        char probe[8300];
        cli_pattern_name(probe, sizeof probe, a->out, 0);
        if (!elsa_mesh_file_supported(probe))
            return cli_usage_error("conformal", "-o '%s': not a mesh file name (.obj, .off, "
                                   ".ply)", a->out);
    }
    if (a->sphere && !elsa_mesh_file_supported(a->sphere))
        return cli_usage_error("conformal", "--sphere '%s': not a mesh file name", a->sphere);
    const char *outs[3] = {a->out, a->factors, a->sphere};
    return cli_check_files("conformal", &a->path, 1, outs, 3, (int)a->steps);
}

/* What a run holds; conformal_free releases it. */
typedef struct conformal_run {
    elsa_context *ctx;
    elsa_mesh *m, *frame_mesh; /* the input; a copy the sphere and frames are written as */
    elsa_topology *t;
    elsa_conformal_sphere *sph;
    elsa_conformal_morph *morph;
    double *L, *X;             /* E input lengths, V x 3 frame positions */
    frame_row *rows;           /* the frames done */
    int nframes;
    FILE *txt;                 /* the text report: stdout, stderr with --json, or none */
    cli_progress prog;
    double t0;
    char fail_msg[1200];       /* why the morph stopped, for --json */
} conformal_run;

static void conformal_free(conformal_run *u)
{
    elsa_conformal_morph_free(&u->morph);
    elsa_conformal_sphere_free(&u->sph);
    elsa_topology_free(&u->t);
    elsa_mesh_free(&u->m);
    elsa_mesh_free(&u->frame_mesh);
    free(u->L);
    free(u->X);
    free(u->rows);
    elsa_context_free(&u->ctx);
}

/* The mesh, its topology and edge lengths; --pole checked against it. */
static int conformal_read(const conformal_args *a, conformal_run *u)
{
    int rc = elsa_mesh_read(u->ctx, a->path, &a->ro, &u->m, NULL);
    if (!rc && (rc = elsa_topology_alloc(u->ctx, u->m->V, u->m->F, u->m->faces, &u->t)))
        elsa_error_prefix(u->ctx, "%s: ", a->path);
    if (rc)
        return cli_fail("conformal", u->ctx);
    if (a->pole >= u->t->V)
        return cli_usage_error("conformal", "--pole %ld: out of range 0..%d", a->pole,
                               u->t->V - 1);
    u->L = malloc(sizeof(double) * (size_t)u->t->E);
    if (!u->L)
        return cli_error("conformal", CLI_IO, "out of memory");
    elsa_mesh_edge_lengths(u->t, u->m->X, u->L);
    return CLI_OK;
}

/* The conformal factors to the sphere and the spherical mesh. */
static int conformal_sphere(const conformal_args *a, conformal_run *u)
{
    elsa_conformal_options co = elsa_conformal_options_default();
    co.pole = (int32_t)a->pole;
    co.defect_tol = a->tol;
    cli_progress_start(&u->prog, "conformal", 1 + (a->out ? a->steps : 0), a->quiet);
    cli_progress_note(&u->prog, 0, "conformal factors to the sphere");
    if (elsa_conformal_sphere_alloc(u->ctx, u->t, u->L, u->m->X, &co, &u->sph)) {
        elsa_error_prefix(u->ctx, "%s: ", a->path);
        return cli_fail("conformal", u->ctx);
    }
    return CLI_OK;
}

static void conformal_print_sphere(const conformal_args *a, const conformal_run *u)
{
    const elsa_topology *t = u->t;
    const elsa_conformal_sphere *sph = u->sph;
    const elsa_conformal_report *fr = &sph->flatten;
    FILE *txt = u->txt;
    fprintf(txt, "%s: V %d  E %d  F %d, pole %d (degree %d)\n", a->path, t->V, t->E, t->F,
            sph->pole, elsa_topology_degree(t, sph->pole));
    fprintf(txt, "flatten: %d free vertices, %d Newton step%s (%d halving%s), largest angle "
            "defect %.3g -> %.3g, %.3f s\n", fr->free_vertices, fr->iterations,
            fr->iterations == 1 ? "" : "s", fr->halvings, fr->halvings == 1 ? "" : "s",
            fr->defect_initial, fr->defect, sph->seconds_flatten);
    fprintf(txt, "sphere: centring %d iteration%s |centroid| %.2g, radius error %.2g, "
            "conformal residual %.2g, spherical area / 4pi %.15f, inverted faces %d, "
            "%.3f s\n", sph->centring_iterations, sph->centring_iterations == 1 ? "" : "s",
            sph->centroid_norm, sph->radius_error, sph->conformal_residual,
            sph->spherical_area / (4 * M_PI), sph->inverted_faces, sph->seconds_total);
    double umin = INFINITY, umax = -INFINITY;
    for (int32_t i = 0; i < t->V; i++) {
        umin = fmin(umin, sph->u[i]);
        umax = fmax(umax, sph->u[i]);
    }
    fprintf(txt, "factors: u in [%.6g, %.6g]\n", umin, umax);
}

/* --factors and --sphere; the copy of the mesh the sphere and frames use. */
static int conformal_write_sphere(const conformal_args *a, conformal_run *u)
{
    if (a->factors && write_factors(u->ctx, a->factors, u->t->V, u->sph->u))
        return cli_fail("conformal", u->ctx);
    if ((a->sphere || a->out) && elsa_mesh_copy(u->ctx, u->m, &u->frame_mesh))
        return cli_fail("conformal", u->ctx);
    if (a->sphere) {
        memcpy(u->frame_mesh->X, u->sph->X, sizeof(double) * 3 * (size_t)u->t->V);
        if (elsa_mesh_write(u->ctx, a->sphere, u->frame_mesh, NULL))
            return cli_fail("conformal", u->ctx);
    }
    return CLI_OK;
}

static void print_frame(FILE *txt, int i, const frame_row *r, const char *fpath)
{
    fprintf(txt, "frame %d k=%.4f: closure %.3g rms_rel %.3g max_rel %.3g flips %d "
            "time %.3f s%s -> %s\n", i, r->k, r->closure, r->rms_rel, r->max_rel,
            r->flips, r->seconds, r->converged ? "" : " (dihedral not converged)", fpath);
    if (r->clamped)
        fprintf(txt, "  clamped: %d face%s violated a triangle inequality; %d edge%s "
                "shortened, by up to %.3g%%\n", r->bad_faces, r->bad_faces == 1 ? "" : "s",
                r->clamped, r->clamped == 1 ? "" : "s", 100 * r->clamp_max_rel);
}

/* Morph frame i of the steps: embedded, recorded in u->rows, written. */
static int conformal_frame(const conformal_args *a, conformal_run *u, int i)
{
    double k = (double)i / (double)(a->steps - 1);
    elsa_conformal_frame f;
    double tf = elsa_now();
    cli_progress_note(&u->prog, 1 + i, "morph frame %d of %ld", i + 1, a->steps);
    int rc = elsa_conformal_morph_frame(u->ctx, u->morph, k, a->violation, u->X, &f);
    if (rc) {
        snprintf(u->fail_msg, sizeof u->fail_msg, "frame %d of %ld: %s", i, a->steps,
                 elsa_context_message(u->ctx));
        return cli_error("conformal", elsa_exit_code(rc), "%s", u->fail_msg);
    }
    frame_row *r = &u->rows[u->nframes++];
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
    cli_pattern_name(fpath, sizeof fpath, a->out, i);
    memcpy(u->frame_mesh->X, u->X, sizeof(double) * 3 * (size_t)u->t->V);
    if (elsa_mesh_write(u->ctx, fpath, u->frame_mesh, NULL))
        return cli_fail("conformal", u->ctx);
    if (u->txt)
        print_frame(u->txt, i, r, fpath);
    return CLI_OK;
}

/* The morph: its frames' buffers and the one analysis they share. */
static int conformal_morph(const conformal_args *a, conformal_run *u)
{
    u->rows = calloc((size_t)a->steps, sizeof *u->rows);
    u->X = malloc(sizeof(double) * 3 * (size_t)u->t->V);
    if (!u->rows || !u->X)
        return cli_error("conformal", CLI_IO, "out of memory");
    if (elsa_conformal_morph_alloc(u->ctx, u->t, u->m->X, u->sph->u, a->blend ? u->sph->X : NULL,
                                   NULL, &u->morph))
        return cli_fail("conformal", u->ctx);
    return CLI_OK;
}

static void conformal_print_json(const conformal_args *a, const conformal_run *u)
{
    const elsa_conformal_sphere *sph = u->sph;
    const elsa_conformal_report *fr = &sph->flatten;
    printf("{\n  \"file\": ");
    cli_json_string(stdout, a->path);
    printf(",\n  \"V\": %d, \"E\": %d, \"F\": %d, \"pole\": %d,\n", u->t->V, u->t->E, u->t->F,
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
    for (int i = 0; i < u->nframes; i++) {
        const frame_row *r = &u->rows[i];
        printf("%s\n    {\"k\": %.17g, \"closure_energy\": %.17g, \"rms_rel\": %.17g, "
               "\"max_rel\": %.17g, \"flips\": %d, \"converged\": %s, \"bad_faces\": %d, "
               "\"clamped_edges\": %d, \"clamp_max_rel\": %.17g, \"seconds\": %.6f}",
               i ? "," : "", r->k, r->closure, r->rms_rel, r->max_rel, r->flips,
               r->converged ? "true" : "false", r->bad_faces, r->clamped, r->clamp_max_rel,
               r->seconds);
    }
    printf("%s],\n  \"error\": ", u->nframes ? "\n  " : "");
    if (*u->fail_msg)
        cli_json_string(stdout, u->fail_msg);
    else
        printf("null");
    printf(",\n  \"seconds\": %.6f\n}\n", elsa_now() - u->t0);
}

int elsa_cmd_conformal(int argc, char **argv)
{
    conformal_args a;
    memset(&a, 0, sizeof a);
    a.steps = 5;
    a.pole = -1;
    a.violation = ELSA_CONFORMAL_REFUSE;
    a.blend = 1;
    a.tol = 1e-10;
    a.ro = elsa_mesh_file_read_options_default();
    int code = conformal_parse(argc, argv, &a);
    if (!code)
        code = conformal_check(&a);
    if (code)
        return code < 0 ? CLI_OK : code;
    conformal_run u;
    memset(&u, 0, sizeof u);
    u.txt = a.quiet ? NULL : a.json ? stderr : stdout;
    if (!(u.ctx = elsa_context_alloc()))
        return cli_error("conformal", CLI_IO, "out of memory");
    u.t0 = elsa_now();
    code = conformal_read(&a, &u);
    if (!code)
        code = conformal_sphere(&a, &u);
    if (!code && u.txt)
        conformal_print_sphere(&a, &u);
    if (!code)
        code = conformal_write_sphere(&a, &u);
    if (!code && a.out)
        code = conformal_morph(&a, &u);
    if (code) {
        conformal_free(&u);
        return code;
    }
    for (int i = 0; a.out && i < a.steps && !code; i++)
        code = conformal_frame(&a, &u, i);
    if (!code) {
        cli_progress_step(&u.prog, u.prog.total);
        cli_progress_end(&u.prog);
    }
    if (a.json) /* also after a failed frame: the frames before it and the error */
        conformal_print_json(&a, &u);
    conformal_free(&u);
    return code;
}

typedef struct close_holes_args {
    const char *path, *out;
    int json, quiet;
    elsa_close_holes_options o;
    elsa_mesh_file_read_options ro;
} close_holes_args;

/* Parses argv into a and checks the files: CLI_OK, -1 after --help, or the
 * exit code of a usage error (printed). */
static int close_holes_parse(int argc, char **argv, close_holes_args *a)
{
    enum { O_RINGS = 256, O_BULGE, O_JSON };
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, {"rings", required_argument, NULL, O_RINGS},
        {"bulge", required_argument, NULL, O_BULGE}, {"triangulate", no_argument, NULL, 't'},
        {"json", no_argument, NULL, O_JSON},      {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},         {NULL, 0, NULL, 0}};
    int c;
    long rings = 0;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:tqh", longopts)) != -1) {
        switch (c) {
        case 'o': a->out = optarg; break;
        case O_RINGS:
            if (parse_int(optarg, 0, 1000, &rings))
                return cli_usage_error("close-holes", "--rings '%s': need an integer in "
                                       "0..1000", optarg);
            a->o.rings = (int32_t)rings;
            break;
        case O_BULGE:
            if (parse_double(optarg, &a->o.bulge) ||
                fabs(a->o.bulge) > ELSA_CLOSE_HOLES_MAX_BULGE)
                return cli_usage_error("close-holes", "--bulge '%s': need a number in -%g..%g",
                                       optarg, ELSA_CLOSE_HOLES_MAX_BULGE,
                                       ELSA_CLOSE_HOLES_MAX_BULGE);
            break;
        case 't': a->ro.triangulate = 1; break;
        case O_JSON: a->json = 1; break;
        case 'q': a->quiet = 1; break;
        case 'h': fputs(close_holes_help, stdout); return -1;
        default: return cli_unknown_option("close-holes");
        }
    }
    if (argc - optind != 1)
        return cli_usage_error("close-holes", argc - optind < 1 ? "no mesh given"
                                                                : "one mesh at a time");
    if (!a->out)
        return cli_usage_error("close-holes", "no output given (-o CLOSED)");
    if (!elsa_mesh_file_supported(a->out))
        return cli_usage_error("close-holes", "-o '%s': not a mesh file name", a->out);
    a->path = argv[optind];
    return cli_check_outputs("close-holes", &a->path, 1, &a->out, 1);
}

static void close_holes_print(const close_holes_args *a, const elsa_close_holes_report *rep,
                              const elsa_mesh *r)
{
    if (a->json) {
        printf("{\"file\": ");
        cli_json_string(stdout, a->path);
        printf(", \"output\": ");
        cli_json_string(stdout, a->out);
        printf(", \"loops\": %d, \"longest_loop\": %d, \"vertices_added\": %d, "
               "\"faces_added\": %d, \"V\": %d, \"F\": %d}\n", rep->loops, rep->longest_loop,
               rep->vertices_added, rep->faces_added, r->V, r->F);
    } else if (!a->quiet) {
        if (rep->loops == 0)
            printf("%s: already closed; copied unchanged to %s\n", a->path, a->out);
        else
            printf("%s: closed %d boundary loop%s (longest %d vertices): added %d vert%s "
                   "and %d faces; %s has V %d F %d\n", a->path, rep->loops,
                   rep->loops == 1 ? "" : "s", rep->longest_loop, rep->vertices_added,
                   rep->vertices_added == 1 ? "ex" : "ices", rep->faces_added, a->out, r->V,
                   r->F);
    }
}

int elsa_cmd_close_holes(int argc, char **argv)
{
    close_holes_args a;
    memset(&a, 0, sizeof a);
    a.o = elsa_close_holes_options_default();
    a.ro = elsa_mesh_file_read_options_default();
    int code = close_holes_parse(argc, argv, &a);
    if (code)
        return code < 0 ? CLI_OK : code;
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("close-holes", CLI_IO, "out of memory");
    elsa_mesh *m = NULL, *r = NULL;
    elsa_close_holes_report rep;
    int rc = elsa_mesh_read(ctx, a.path, &a.ro, &m, NULL);
    if (!rc && (rc = elsa_conformal_close_holes(ctx, m, &a.o, &r, &rep)))
        elsa_error_prefix(ctx, "%s: ", a.path);
    if (!rc)
        rc = elsa_mesh_write(ctx, a.out, r, NULL);
    if (rc)
        code = cli_fail("close-holes", ctx);
    else
        close_holes_print(&a, &rep, r);
    elsa_mesh_free(&m);
    elsa_mesh_free(&r);
    elsa_context_free(&ctx);
    return code;
}
