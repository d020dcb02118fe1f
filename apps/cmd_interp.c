/* elsa interp: in-betweens and whole sequences from a few key meshes. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

static const char *interp_help =
    "usage: elsa interp [options] A B [C [D]] -o OUT\n\n"
    "Interpolates K meshes of one connectivity in the space of their edge lengths:\n"
    "each frame's target lengths are the weighted combination of the inputs'\n"
    "lengths (its bending targets the circular combination of theirs), realised\n"
    "by the embedder as a statistical target of the inputs (embed/target.h: the\n"
    "closure solve from the better of the warm start and the inputs' own angles;\n"
    "where the lengths cannot be met an elastic-shell compromise, bent toward the\n"
    "combined angles, from the better of the previous frame and the\n"
    "reconstruction).  Frames reuse one analysis of the topology and are rigidly\n"
    "aligned to the previous frame.  Inputs are mesh files (OBJ, OFF, PLY, STL)\n"
    "or rows of a store as STORE.h5:NAME or STORE.h5:#ROW.\n\n"
    "paths (weights of frame i):\n"
    "  2 inputs  linear (1-t, t), t from 0 to 1 in N frames, both ends included;\n"
    "            --range T0:T1 extrapolates beyond the inputs (e.g. -0.5:1.5)\n"
    "  4 inputs  bilinear ((1-u)(1-v), u(1-v), (1-u)v, uv) with A, B, C, D at the\n"
    "            corners (0,0), (1,0), (0,1), (1,1) of the unit square, along the\n"
    "            circle --center U,V (0.5,0.5) --radius R (0.5) from --phase DEG (0),\n"
    "            N frames round the loop (the start is not repeated)\n"
    "  3 inputs  barycentric along a closed Catmull-Rom spline through the points\n"
    "            --through \"w1,w2,w3;w1,w2,w3;...\" (at least 3; default\n"
    "            \"0.8,0.1,0.1;0.1,0.8,0.1;0.1,0.1,0.8\"), N frames round the loop\n"
    "  any K     --weights-csv FILE: one frame per row of K weights (a non-numeric\n"
    "            first line is a header; '#' lines are skipped)\n"
    "            --weights W1,...,WK: a single frame\n"
    "  --path linear|bilinear|spline picks one explicitly (default by K).\n"
    "Weights of a frame sum to 1; negative weights extrapolate.  Targets outside\n"
    "the triangle inequalities are refused (exit 2, naming the frame and face)\n"
    "unless --clamp.\n\n"
    "options:\n"
    "  -n, --frames N          frames (default 10)\n"
    "  -o, --output OUT        a file pattern with one %d or %0Nd (N 1..9), e.g.\n"
    "                          out_%04d.obj (also in the folder part: f%d/a.obj,\n"
    "                          each folder must exist); or a folder:\n"
    "                          OUT/out_0000.obj ...\n"
    "                          (created if absent); a single frame (--weights) may\n"
    "                          name a plain file.  Files are written atomically.\n"
    "      --format FMT        obj (default), ply or off, for a folder OUT\n"
    "  -k, --keyframe-every K  embed only every K-th frame (and the last); fill\n"
    "                          between by interpolating the key frames' bending\n"
    "                          angles and running the linear reconstruction only\n"
    "      --squared           interpolate squared lengths (quad-diagonal meshes)\n"
    "      --vertex            plain linear interpolation of the positions after\n"
    "                          rigid alignment of the inputs to the first\n"
    "      --warm MODE         predict (default: previous angles plus the change of\n"
    "                          the combined input angles), previous, none (cold),\n"
    "                          anchored (cold; warm again where cold flips faces)\n"
    "      --clamp             clamp faces outside the triangle inequalities (the\n"
    "                          longest side shortened to just inside) and go on\n"
    "      --margin M          how far inside, relative (default 0.001)\n"
    "      --no-align          do not align frames to the previous frame\n"
    "      --report FILE.csv   one row per frame: weights, closure energy, rms_rel,\n"
    "                          max_rel, per-edge rel rms, flips, volume, outside,\n"
    "                          self-intersections, compromise, usable, time\n"
    "      --plain             the plain embedder with its retries (not judged by\n"
    "                          the inputs, no compromise)\n"
    "      --outside-margin RAD  widening of the inputs' bending range (0.3)\n"
    "      --outside-max F     a frame with more than this fraction of its edges\n"
    "                          outside is not usable (default 0.02)\n"
    "      --json              the summary as JSON on stdout\n"
    "      --strict            stop at the first frame that failed or is not usable,\n"
    "                          without writing it\n"
    "  -t, --triangulate       split polygons of the inputs into fans\n"
    "      --progress          a line per step on stderr with the elapsed time\n"
    "                          (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet             no progress and no summary (errors still shown)\n"
    "  -h, --help              this text\n\n"
    "Quality is measured against each frame's own target lengths, and its\n"
    "plausibility against the inputs: 'outside' (the fraction of interior edges\n"
    "bent beyond the inputs' range) and its self-intersecting face pairs (against\n"
    "the most an input has).  A frame whose targets are not exactly realisable is\n"
    "a compromise: its closure energy and length errors say how far.\n\n"
    "exit status: 0 ok, 1 usage (bad option, --frames, weights that do not sum to\n"
    "1), 2 bad input (unreadable mesh content, connectivity that differs between\n"
    "inputs, a bad weights CSV, refused extrapolation), 3 a solve failed or a frame\n"
    "is not usable (off by more than 50%, crumpled or self-intersecting beyond the\n"
    "inputs; the frames are written, unless --strict), 4 I/O failure.\n";

enum { PATH_AUTO, PATH_LINEAR, PATH_BILINEAR, PATH_SPLINE, PATH_CSV, PATH_SINGLE };
static const char *path_names[] = {"auto", "linear", "bilinear", "spline", "csv", "weights"};

typedef struct interp_args {
    int frames, path, keyframe_every, squared, vertex, warm, clamp, align, json, strict, quiet;
    int plain;
    double margin, t0, t1, cu, cv, radius, phase, outside_margin, outside_max;
    const char *output, *format, *report, *weights_csv, *through;
    double *weights;
    int n_weights;
    elsa_read_options ro;
} interp_args;

static int parse_int(const char *text, int lo, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end || errno || v < lo || v > 100000000)
        return -1;
    *out = (int)v;
    return 0;
}

static int parse_double(const char *text, double *out)
{
    char *end;
    double v = strtod(text, &end);
    if (end == text || *end || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static int parse_pair(const char *text, double *a, double *b, char sep)
{
    char *end;
    *a = strtod(text, &end);
    if (end == text || *end != sep)
        return -1;
    const char *p = end + 1;
    *b = strtod(p, &end);
    if (end == p || *end || !isfinite(*a) || !isfinite(*b))
        return -1;
    return 0;
}

static int parse(int argc, char **argv, interp_args *a)
{
    static const struct option longopts[] = {
        {"frames", required_argument, NULL, 'n'},  {"output", required_argument, NULL, 'o'},
        {"format", required_argument, NULL, 'F'},  {"keyframe-every", required_argument, NULL, 'k'},
        {"squared", no_argument, NULL, 'S'},       {"vertex", no_argument, NULL, 'V'},
        {"warm", required_argument, NULL, 'W'},    {"clamp", no_argument, NULL, 'c'},
        {"margin", required_argument, NULL, 'm'},  {"no-align", no_argument, NULL, 'A'},
        {"report", required_argument, NULL, 'r'},  {"json", no_argument, NULL, 'j'},
        {"strict", no_argument, NULL, 'x'},        {"path", required_argument, NULL, 'p'},
        {"range", required_argument, NULL, 'R'},   {"center", required_argument, NULL, 'C'},
        {"radius", required_argument, NULL, 'd'},  {"phase", required_argument, NULL, 'P'},
        {"through", required_argument, NULL, 'T'}, {"weights-csv", required_argument, NULL, 'w'},
        {"weights", required_argument, NULL, 'X'}, {"triangulate", no_argument, NULL, 't'},
        {"quiet", no_argument, NULL, 'q'},         {"help", no_argument, NULL, 'h'},
        {"plain", no_argument, NULL, 'L'},         {"outside-margin", required_argument, NULL, 'G'},
        {"outside-max", required_argument, NULL, 'M'}, {NULL, 0, NULL, 0}};
    int c, frames_given = 0;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "n:o:k:tqh", longopts)) != -1) {
        switch (c) {
        case 'n':
            if (parse_int(optarg, 1, &a->frames))
                return cli_usage_error("interp", "--frames '%s': need a whole number "
                                       "in 1..100000000", optarg);
            frames_given = 1;
            break;
        case 'o': a->output = optarg; break;
        case 'F':
            if (strcmp(optarg, "obj") && strcmp(optarg, "ply") && strcmp(optarg, "off"))
                return cli_usage_error("interp", "--format '%s': obj, ply or off", optarg);
            a->format = optarg;
            break;
        case 'k':
            if (parse_int(optarg, 1, &a->keyframe_every))
                return cli_usage_error("interp", "--keyframe-every '%s': need a whole number "
                                       "in 1..100000000", optarg);
            break;
        case 'S': a->squared = 1; break;
        case 'V': a->vertex = 1; break;
        case 'W':
            if (!strcmp(optarg, "predict"))
                a->warm = ELSA_WARM_PREDICT;
            else if (!strcmp(optarg, "previous"))
                a->warm = ELSA_WARM_PREVIOUS;
            else if (!strcmp(optarg, "none"))
                a->warm = ELSA_WARM_NONE;
            else if (!strcmp(optarg, "anchored"))
                a->warm = ELSA_WARM_ANCHORED;
            else
                return cli_usage_error("interp", "--warm '%s': predict, previous, none or "
                                       "anchored", optarg);
            break;
        case 'c': a->clamp = 1; break;
        case 'm':
            if (parse_double(optarg, &a->margin) || !(a->margin > 0 && a->margin < 0.5))
                return cli_usage_error("interp", "--margin '%s': need a number in (0, 0.5)",
                                       optarg);
            break;
        case 'A': a->align = 0; break;
        case 'L': a->plain = 1; break;
        case 'G':
            if (parse_double(optarg, &a->outside_margin) ||
                !(a->outside_margin >= 0 && a->outside_margin <= 3.15))
                return cli_usage_error("interp", "--outside-margin '%s': need radians in "
                                       "0..3.15", optarg);
            break;
        case 'M':
            if (parse_double(optarg, &a->outside_max) ||
                !(a->outside_max >= 0 && a->outside_max <= 1))
                return cli_usage_error("interp", "--outside-max '%s': need a fraction in 0..1",
                                       optarg);
            break;
        case 'r': a->report = optarg; break;
        case 'j': a->json = 1; break;
        case 'x': a->strict = 1; break;
        case 'p':
            if (!strcmp(optarg, "linear"))
                a->path = PATH_LINEAR;
            else if (!strcmp(optarg, "bilinear"))
                a->path = PATH_BILINEAR;
            else if (!strcmp(optarg, "spline"))
                a->path = PATH_SPLINE;
            else
                return cli_usage_error("interp", "--path '%s': linear, bilinear or spline",
                                       optarg);
            break;
        case 'R':
            if (parse_pair(optarg, &a->t0, &a->t1, ':'))
                return cli_usage_error("interp", "--range '%s': need T0:T1", optarg);
            break;
        case 'C':
            if (parse_pair(optarg, &a->cu, &a->cv, ','))
                return cli_usage_error("interp", "--center '%s': need U,V", optarg);
            break;
        case 'd':
            if (parse_double(optarg, &a->radius) || a->radius < 0)
                return cli_usage_error("interp", "--radius '%s': need a number >= 0", optarg);
            break;
        case 'P':
            if (parse_double(optarg, &a->phase))
                return cli_usage_error("interp", "--phase '%s': need degrees", optarg);
            break;
        case 'T': a->through = optarg; break;
        case 'w': a->weights_csv = optarg; break;
        case 'X':
            free(a->weights);
            a->weights = NULL;
            a->n_weights = cli_parse_doubles("interp", optarg, &a->weights);
            if (a->n_weights < 0)
                return CLI_USAGE;
            break;
        case 't': a->ro.triangulate = 1; break;
        case 'q': a->quiet = 1; break;
        case 'h': fputs(interp_help, stdout); return -1;
        default: return cli_unknown_option("interp");
        }
    }
    if (a->weights && a->weights_csv)
        return cli_usage_error("interp", "--weights and --weights-csv exclude each other");
    if (a->weights && frames_given && a->frames != 1)
        return cli_usage_error("interp", "--weights gives one frame; --frames %d contradicts it",
                               a->frames);
    if (a->weights_csv && frames_given)
        return cli_usage_error("interp", "--weights-csv gives the frames; drop --frames");
    if (!a->output)
        return cli_usage_error("interp", "no output given (-o OUT)");
    return CLI_OK; /* the outputs are checked once the frame names are known */
}

/* Every file interp reads (the inputs and the weights CSV) against every
 * file it writes (each frame's name, the report). */
static int check_files(const interp_args *a, int K, char *const *inputs, const char *pattern,
                       int frames)
{
    const char **in = malloc(sizeof *in * ((size_t)K + 1));
    if (!in)
        return cli_error("interp", CLI_IO, "out of memory");
    for (int k = 0; k < K; k++)
        in[k] = inputs[k];
    in[K] = a->weights_csv;
    const char *out[2] = {pattern, a->report};
    int code = cli_check_files("interp", in, K + 1, out, 2, frames);
    free(in);
    return code;
}

/* Parses "a,b,c;a,b,c;..." into m x 3 points. */
static int parse_through(const char *text, double **P, int *m)
{
    int n = 1;
    for (const char *p = text; *p; p++)
        n += *p == ';';
    double *v = malloc(sizeof(double) * 3 * (size_t)n);
    if (!v)
        return -1;
    const char *p = text;
    for (int j = 0; j < n; j++) {
        for (int k = 0; k < 3; k++) {
            char *end;
            v[3 * j + k] = strtod(p, &end);
            char want = k < 2 ? ',' : (j < n - 1 ? ';' : '\0');
            if (end == p || *end != want) {
                free(v);
                return -1;
            }
            p = end + (*end != '\0');
        }
    }
    *P = v;
    *m = n;
    return 0;
}

/* Why a key frame is not usable, as elsa_embed_result_usable words it. */
static void frame_failure(const elsa_interp_frame *fr, char *buf, size_t size)
{
    elsa_embed_result r;
    memset(&r, 0, sizeof r);
    r.converged = fr->converged;
    r.dihedral.stop = fr->stop;
    r.closure_energy = fr->closure_energy;
    r.max_rel = fr->max_rel;
    r.max_rel_edge = fr->max_rel_edge;
    r.outside = fr->outside;
    r.outside_max = fr->outside_max;
    r.self_intersections = fr->self_intersections;
    r.example_intersections = fr->input_intersections;
    elsa_embed_result_usable(&r, buf, size);
}

typedef struct summary {
    double max_rel, rms_rel, rms_rel_edge, closure, outside;
    int64_t intersections, input_intersections;
    int max_rel_frame, outside_frame, flips, failed, not_converged, poor, clamped_frames,
        clamped_faces, written, compromises;
    char first_poor[320];       /* why the first poor frame is not usable */
    double seconds_frames, seconds_write;
    double vol_min, vol_max;
} summary;

static void json_summary(const interp_args *a, const char *path_name, int K, char **inputs,
                         const elsa_topology *t, int n, const summary *s, double analysis,
                         double total, const char *first, const char *last)
{
    printf("{\n  \"inputs\": [");
    for (int k = 0; k < K; k++) {
        cli_json_string(stdout, inputs[k]);
        printf(k < K - 1 ? ", " : "]");
    }
    printf(",\n  \"V\": %d, \"E\": %d, \"F\": %d, \"closed\": %s,\n", t->V, t->E, t->F,
           t->n_boundary_edges ? "false" : "true");
    printf("  \"path\": \"%s\", \"mode\": \"%s\", \"keyframe_every\": %d, \"squared\": %s,\n",
           path_name, a->vertex ? "vertex" : "embed", a->keyframe_every,
           a->squared ? "true" : "false");
    printf("  \"frames\": %d, \"written\": %d, \"failed\": %d, \"not_converged\": %d, "
           "\"poor\": %d,\n", n, s->written, s->failed, s->not_converged, s->poor);
    printf("  \"max_rel\": %.9g, \"max_rel_frame\": %d, \"max_rms_rel\": %.9g, "
           "\"max_rms_rel_edge\": %.9g, \"max_closure_energy\": %.9g, \"flips\": %d,\n",
           s->max_rel, s->max_rel_frame, s->rms_rel, s->rms_rel_edge, s->closure, s->flips);
    printf("  \"clamped_frames\": %d, \"clamped_faces\": %d,\n", s->clamped_frames,
           s->clamped_faces);
    printf("  \"max_outside\": %.6g, \"max_outside_frame\": %d, \"max_self_intersections\": "
           "%lld, \"input_intersections\": %lld, \"compromises\": %d,\n", s->outside,
           s->outside_frame, (long long)s->intersections, (long long)s->input_intersections,
           s->compromises);
    if (isfinite(s->vol_min))
        printf("  \"volume\": {\"min\": %.12g, \"max\": %.12g},\n", s->vol_min, s->vol_max);
    printf("  \"seconds\": {\"analysis\": %.6f, \"frames\": %.6f, \"write\": %.6f, "
           "\"total\": %.6f},\n", analysis, s->seconds_frames, s->seconds_write, total);
    printf("  \"first_output\": ");
    cli_json_string(stdout, first);
    printf(", \"last_output\": ");
    cli_json_string(stdout, last);
    printf("\n}\n");
}

int elsa_cmd_interp(int argc, char **argv)
{
    const char *cmd = "interp";
    interp_args a;
    memset(&a, 0, sizeof a);
    a.frames = 10;
    a.keyframe_every = 1;
    a.warm = ELSA_WARM_PREDICT;
    a.align = 1;
    a.margin = 1e-3;
    a.outside_margin = ELSA_OUTSIDE_MARGIN;
    a.outside_max = elsa_target_options_default().outside_max;
    a.t0 = 0;
    a.t1 = 1;
    a.cu = a.cv = 0.5;
    a.radius = 0.5;
    a.format = "obj";
    a.ro = elsa_read_options_default();
    int code = parse(argc, argv, &a);
    if (code) {
        free(a.weights);
        return code < 0 ? CLI_OK : code;
    }
    int K = argc - optind;
    char **inputs = argv + optind;
    if (K < 1 || (K < 2 && !a.weights && !a.weights_csv)) {
        free(a.weights);
        return cli_usage_error(cmd, "need at least two input meshes");
    }
    /* the path kind */
    int path = a.path;
    if (a.weights)
        path = PATH_SINGLE;
    else if (a.weights_csv)
        path = PATH_CSV;
    else if (path == PATH_AUTO)
        path = K == 2 ? PATH_LINEAR : K == 3 ? PATH_SPLINE : K == 4 ? PATH_BILINEAR : PATH_AUTO;
    const int need[] = {0, 2, 4, 3};
    if (path == PATH_AUTO || (path <= PATH_SPLINE && need[path] != K)) {
        free(a.weights);
        if (path == PATH_AUTO)
            return cli_usage_error(cmd, "%d inputs: give --weights-csv or --weights (the "
                                   "built-in paths take 2, 3 or 4 meshes)", K);
        return cli_usage_error(cmd, "the %s path takes %d meshes, not %d", path_names[path],
                               need[path], K);
    }
    if (path == PATH_SINGLE && a.n_weights != K) {
        free(a.weights);
        return cli_usage_error(cmd, "--weights has %d value%s for %d input meshes",
                               a.n_weights, a.n_weights == 1 ? "" : "s", K);
    }
    int pk = cli_pattern_kind(a.output);
    if (pk < 0) {
        free(a.weights);
        return cli_usage_error(cmd, "-o '%s': a pattern needs exactly one %%d or %%0Nd "
                               "(N 1..9), such as %%04d (write %%%% for a literal %%)", a.output);
    }
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx) {
        free(a.weights);
        return cli_error(cmd, CLI_IO, "out of memory");
    }
    double t_start = elsa_now();
    elsa_interp_path *P = NULL;
    elsa_mesh_set *set = NULL;
    elsa_topology *topo = NULL;
    elsa_interp *s = NULL;
    double *Xf = NULL, *through = NULL;
    char *pattern = NULL;
    FILE *rep = NULL;
    char rep_tmp[4200] = "";
    summary sm;
    memset(&sm, 0, sizeof sm);
    sm.vol_min = INFINITY;
    sm.vol_max = -INFINITY;
    sm.max_rel_frame = -1;
    sm.outside = -1;
    sm.outside_frame = -1;
    sm.intersections = sm.input_intersections = -1;
    char first_out[4200] = "", last_out[4200] = "";
    int made_folder = 0; /* -o DIR created here: removed again when nothing was written */
    /* the path (usage errors before any file is read) */
    int rc = ELSA_OK;
    switch (path) {
    case PATH_LINEAR:
        if (a.frames < 2 && (a.t0 != a.t1)) {
            code = cli_usage_error(cmd, "--frames %d: a linear path needs at least 2 frames",
                                   a.frames);
            goto done;
        }
        rc = elsa_interp_path_linear(ctx, a.frames, a.t0, a.t1, &P);
        break;
    case PATH_BILINEAR:
        rc = elsa_interp_path_bilinear(ctx, a.frames, a.cu, a.cv, a.radius,
                                       a.phase * M_PI / 180, &P);
        break;
    case PATH_SPLINE: {
        int m = 0;
        if (parse_through(a.through ? a.through : "0.8,0.1,0.1;0.1,0.8,0.1;0.1,0.1,0.8",
                          &through, &m)) {
            code = cli_usage_error(cmd, "--through '%s': need \"w1,w2,w3;w1,w2,w3;...\"",
                                   a.through);
            goto done;
        }
        rc = elsa_interp_path_spline(ctx, a.frames, m, through, &P);
        break;
    }
    case PATH_SINGLE:
        rc = elsa_interp_path_alloc(ctx, 1, K, &P);
        if (!rc) {
            memcpy(P->w, a.weights, sizeof(double) * (size_t)K);
            rc = elsa_interp_path_check(ctx, P, 1e-9);
        }
        break;
    default:
        rc = elsa_interp_path_csv(ctx, a.weights_csv, K, &P);
        break;
    }
    if (rc) {
        code = elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                   : cli_fail(cmd, ctx);
        goto done;
    }
    const int n = P->n;
    /* the output names */
    size_t plen = strlen(a.output) + 64;
    pattern = malloc(plen);
    if (!pattern) {
        code = cli_error(cmd, CLI_IO, "out of memory");
        goto done;
    }
    if (pk == 1)
        snprintf(pattern, plen, "%s", a.output);
    else if (n == 1 && elsa_mesh_file_supported(a.output))
        snprintf(pattern, plen, "%s", a.output); /* no conversion: printed as is */
    else if (elsa_mesh_file_supported(a.output)) {
        code = cli_usage_error(cmd, "-o '%s' names one file, but there are %d frames: give a "
                               "pattern such as out_%%04d.obj or a folder", a.output, n);
        goto done;
    } else {
        struct stat st;
        if (stat(a.output, &st) != 0) {
            if (mkdir(a.output, 0777) != 0) {
                code = cli_error(cmd, CLI_IO, "%s: cannot create the folder: %s", a.output,
                                 strerror(errno));
                goto done;
            }
            made_folder = 1;
        } else if (!S_ISDIR(st.st_mode)) {
            code = cli_usage_error(cmd, "-o '%s' exists and is not a folder; for a sequence "
                                   "give a pattern such as out_%%04d.obj", a.output);
            goto done;
        }
        size_t len = strlen(a.output);
        snprintf(pattern, plen, "%s%sout_%%04d.%s", a.output,
                 len && a.output[len - 1] == '/' ? "" : "/", a.format);
    }
    cli_pattern_name(first_out, sizeof first_out, pattern, 0);
    if (!elsa_mesh_file_supported(first_out)) {
        code = cli_usage_error(cmd, "-o '%s': unknown mesh extension (use .obj, .ply, .off or "
                               ".stl)", first_out);
        goto done;
    }
    code = check_files(&a, K, inputs, pattern, n);
    if (code)
        goto done;
    /* the inputs, one connectivity */
    if (cli_read_mesh_set(ctx, K, inputs, &a.ro, &set)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    if (elsa_topology_alloc(ctx, set->mesh[0]->V, set->mesh[0]->F, set->mesh[0]->faces, &topo)) {
        elsa_error_prefix(ctx, "%s: ", inputs[0]);
        code = cli_fail(cmd, ctx);
        goto done;
    }
    elsa_interp_options o = elsa_interp_options_default();
    o.mode = a.vertex ? ELSA_INTERP_VERTEX : ELSA_INTERP_EMBED;
    o.squared = a.squared;
    o.keyframe_every = a.keyframe_every;
    o.warm = a.warm;
    o.clamp = a.clamp;
    o.clamp_margin = a.margin;
    o.align = a.align;
    o.plausible = !a.plain;
    o.target.outside_margin = a.outside_margin;
    o.target.outside_max = a.outside_max;
    if (elsa_interp_alloc(ctx, topo, K, set->X, &o, &s)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    Xf = malloc(sizeof(double) * 3 * (size_t)topo->V);
    double *Lchk = malloc(sizeof(double) * (size_t)topo->E);
    if (!Xf || !Lchk) {
        free(Lchk);
        code = cli_error(cmd, CLI_IO, "out of memory");
        goto done;
    }
    /* every frame's targets first: a refused extrapolation writes nothing */
    int first_bad = -1;
    char first_warning[400] = "";
    for (int i = 0; i < n; i++) {
        elsa_interp_frame fr;
        memset(&fr, 0, sizeof fr);
        rc = elsa_interp_targets(ctx, s, P->w + (size_t)i * K, Lchk, NULL, &fr);
        if (rc) {
            elsa_error_prefix(ctx, "frame %d: ", i);
            break;
        }
        if (fr.bad_faces) {
            if (first_bad < 0) {
                first_bad = i;
                snprintf(first_warning, sizeof first_warning, "%s", fr.warning);
            }
            sm.clamped_frames++;
            sm.clamped_faces += fr.clamped_faces;
        }
    }
    free(Lchk);
    if (rc) {
        code = elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                   : cli_fail(cmd, ctx);
        goto done;
    }
    if (first_bad >= 0)
        fprintf(stderr, "elsa interp: warning: %d frame%s with targets outside the triangle "
                "inequalities (first: frame %d: %s); %d face%s clamped in all\n",
                sm.clamped_frames, sm.clamped_frames == 1 ? "" : "s", first_bad, first_warning,
                sm.clamped_faces, sm.clamped_faces == 1 ? "" : "s");
    if (elsa_interp_start(ctx, s, P)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    if (a.report) {
        snprintf(rep_tmp, sizeof rep_tmp, "%s.tmp-XXXXXX", a.report);
        int fd = elsa_file_temp(rep_tmp);
        rep = fd >= 0 ? fdopen(fd, "w") : NULL;
        if (!rep) {
            code = cli_error(cmd, CLI_IO, "%s: cannot create: %s", a.report, strerror(errno));
            rep_tmp[0] = '\0';
            goto done;
        }
        fprintf(rep, "frame");
        for (int k = 0; k < K; k++)
            fprintf(rep, ",w%d", k + 1);
        fprintf(rep, ",kind,closure_energy,rms_rel,max_rel,rms_rel_edge,max_rel_edge,flips,"
                     "volume,bad_faces,clamped_faces,converged,iterations,retried,outside,"
                     "self_intersections,compromise,usable,seconds,file\n");
    }
    elsa_mesh out = {topo->V, topo->F, Xf, set->mesh[0]->faces};
    cli_progress prog;
    cli_progress_start(&prog, "interp", n, a.quiet);
    static const char *kinds[] = {"key", "fill", "vertex"};
    for (int i = 0; i < n; i++) {
        elsa_interp_frame fr;
        char name[4200];
        cli_pattern_name(name, sizeof name, pattern, i);
        cli_progress_note(&prog, i, "frame %s", name);
        rc = elsa_interp_next(ctx, s, Xf, NULL, &fr);
        int bad_solve = rc == ELSA_OK && fr.kind == ELSA_FRAME_KEY && !fr.converged;
        if (rc) {
            if (rc != ELSA_ENUMERIC) {
                cli_progress_end(&prog);
                code = cli_fail(cmd, ctx);
                goto done;
            }
            fprintf(stderr, "elsa interp: %s\n", elsa_context_message(ctx));
            sm.failed++;
            if (a.strict)
                break;
            elsa_context_clear(ctx);
            continue;
        }
        if (bad_solve) {
            sm.not_converged++;
            if (a.strict) {
                fprintf(stderr, "elsa interp: frame %d: the closure solve stopped (%s) at energy "
                        "%.3g; not written (--strict)\n", i, elsa_stop_reason_name(fr.stop),
                        fr.closure_energy);
                sm.failed++;
                break;
            }
        }
        /* converged, but no realisation: far off its lengths, crumpled or
         * self-intersecting (flips count against the previous frame: a real
         * motion may make them, so they are no verdict) */
        if (!bad_solve && fr.kind == ELSA_FRAME_KEY && !fr.usable) {
            char why[256];
            frame_failure(&fr, why, sizeof why);
            if (!sm.poor)
                snprintf(sm.first_poor, sizeof sm.first_poor, "frame %d %s", i, why);
            sm.poor++;
            if (a.strict) {
                fprintf(stderr, "elsa interp: frame %d %s; not written (--strict)\n", i, why);
                sm.failed++;
                break;
            }
        }
        if (fr.outside > sm.outside) {
            sm.outside = fr.outside;
            sm.outside_frame = i;
        }
        if (fr.self_intersections > sm.intersections)
            sm.intersections = fr.self_intersections;
        if (fr.input_intersections > sm.input_intersections)
            sm.input_intersections = fr.input_intersections;
        sm.compromises += fr.compromise;
        if (fr.max_rel > sm.max_rel) {
            sm.max_rel = fr.max_rel;
            sm.max_rel_frame = i;
        }
        sm.rms_rel = fmax(sm.rms_rel, fr.rms_rel);
        sm.rms_rel_edge = fmax(sm.rms_rel_edge, fr.rms_rel_edge);
        sm.closure = fmax(sm.closure, fr.closure_energy);
        if (fr.flipped > 0)
            sm.flips += fr.flipped;
        if (!isnan(fr.volume)) {
            sm.vol_min = fmin(sm.vol_min, fr.volume);
            sm.vol_max = fmax(sm.vol_max, fr.volume);
        }
        sm.seconds_frames += fr.seconds;
        double tw = elsa_now();
        if (elsa_mesh_write(ctx, name, &out, NULL)) {
            cli_progress_end(&prog);
            code = cli_fail(cmd, ctx);
            goto done;
        }
        sm.seconds_write += elsa_now() - tw;
        sm.written++;
        snprintf(last_out, sizeof last_out, "%s", name);
        if (rep) {
            fprintf(rep, "%d", i);
            for (int k = 0; k < K; k++)
                fprintf(rep, ",%.17g", P->w[(size_t)i * K + k]);
            fprintf(rep, ",%s,%.9g,%.9g,%.9g,%.9g,%d,%d,%.12g,%d,%d,%d,%d,%d,%.9g,%lld,%d,%d,"
                    "%.6f,", kinds[fr.kind], fr.closure_energy, fr.rms_rel, fr.max_rel,
                    fr.rms_rel_edge, fr.max_rel_edge, fr.flipped, fr.volume, fr.bad_faces,
                    fr.clamped_faces, fr.converged, fr.iterations, fr.retried, fr.outside,
                    (long long)fr.self_intersections, fr.compromise, fr.usable, fr.seconds);
            cli_csv_field(rep, name);
            fputc('\n', rep);
        }
        cli_progress_step(&prog, i + 1);
    }
    cli_progress_end(&prog);
    if (rep) {
        int bad = ferror(rep);
        bad |= fclose(rep) != 0;
        rep = NULL;
        if (bad || rename(rep_tmp, a.report) != 0) {
            code = cli_error(cmd, CLI_IO, "%s: cannot write: %s", a.report, strerror(errno));
            goto done;
        }
        rep_tmp[0] = '\0';
    }
    double total = elsa_now() - t_start;
    const char *pname = path_names[path];
    if (a.json)
        json_summary(&a, pname, K, inputs, topo, n, &sm, elsa_interp_seconds_analysis(s), total,
                     first_out, last_out);
    else if (!a.quiet) {
        printf("elsa interp: %d of %d frames written (%s path, %s) of V %d E %d F %d: %s .. "
               "%s\n", sm.written, n, pname, a.vertex ? "vertex interpolation" : "embedded",
               topo->V, topo->E, topo->F, first_out, last_out);
        if (!a.vertex && a.keyframe_every > 1)
            printf("  key frames every %d frames (and the last)\n", a.keyframe_every);
        printf("  against each frame's target lengths: max_rel %.4g%% (frame %d), rms_rel "
               "max %.4g%%, per-edge rel rms max %.4g%%\n", 100 * sm.max_rel, sm.max_rel_frame,
               100 * sm.rms_rel, 100 * sm.rms_rel_edge);
        printf("  closure energy max %.3g; flipped faces %d", sm.closure, sm.flips);
        if (isfinite(sm.vol_min))
            printf("; volume %.6g .. %.6g", sm.vol_min, sm.vol_max);
        printf("\n");
        if (sm.outside >= 0)
            printf("  outside the inputs' bending range: max %.3g%% (frame %d); self-intersecting "
                   "face pairs max %lld (inputs at most %lld); %d frame%s an elastic-shell "
                   "compromise\n", 100 * sm.outside, sm.outside_frame,
                   (long long)sm.intersections, (long long)sm.input_intersections,
                   sm.compromises, sm.compromises == 1 ? "" : "s");
        if (sm.clamped_frames)
            printf("  %d frames clamped (%d faces)\n", sm.clamped_frames, sm.clamped_faces);
        if (sm.failed || sm.not_converged || sm.poor)
            printf("  %d frame%s failed, %d solve%s stopped before a stationary point, %d frame%s "
                   "not usable\n", sm.failed, sm.failed == 1 ? "" : "s", sm.not_converged,
                   sm.not_converged == 1 ? "" : "s", sm.poor, sm.poor == 1 ? "" : "s");
        printf("  time: analysis %.2f s, frames %.2f s (%.3f s/frame), writing %.2f s, total "
               "%.2f s\n", elsa_interp_seconds_analysis(s), sm.seconds_frames,
               sm.seconds_frames / (n > 0 ? n : 1), sm.seconds_write, total);
    }
    if (sm.poor && !a.strict)
        fprintf(stderr, "elsa interp: %d frame%s not usable (the first: %s); written anyway\n",
                sm.poor, sm.poor == 1 ? "" : "s", sm.first_poor);
    code = sm.failed || sm.not_converged || sm.poor ? CLI_NUMERIC : CLI_OK;
done:
    if (rep)
        fclose(rep);
    if (rep_tmp[0])
        remove(rep_tmp);
    elsa_interp_free(&s);
    elsa_topology_free(&topo);
    elsa_mesh_set_free(&set);
    free(Xf);
    free(through);
    free(pattern);
    if (made_folder)
        rmdir(a.output); /* only when empty: nothing was written into it */
    free(a.weights);
    elsa_interp_path_free(&P);
    elsa_context_free(&ctx);
    return code;
}
