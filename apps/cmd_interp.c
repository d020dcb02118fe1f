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
    int plain, frames_given;
    double margin, t0, t1, cu, cv, radius, phase, outside_margin, outside_max;
    const char *output, *format, *report, *weights_csv, *through;
    double *weights;
    int n_weights;
    elsa_mesh_file_read_options ro;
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

/* An option with a numeric value (its text in optarg) into a; returns 0 or
 * the exit code of a usage error. */
static int parse_value(int c, interp_args *a)
{
    switch (c) {
    case 'n':
        if (parse_int(optarg, 1, &a->frames))
            return cli_usage_error("interp", "--frames '%s': need a whole number "
                                   "in 1..100000000", optarg);
        a->frames_given = 1;
        break;
    case 'k':
        if (parse_int(optarg, 1, &a->keyframe_every))
            return cli_usage_error("interp", "--keyframe-every '%s': need a whole number "
                                   "in 1..100000000", optarg);
        break;
    case 'm':
        if (parse_double(optarg, &a->margin) || !(a->margin > 0 && a->margin < 0.5))
            return cli_usage_error("interp", "--margin '%s': need a number in (0, 0.5)",
                                   optarg);
        break;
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
    case 'X':
        free(a->weights);
        a->weights = NULL;
        a->n_weights = cli_parse_doubles("interp", optarg, &a->weights);
        if (a->n_weights < 0)
            return CLI_USAGE;
        break;
    default: return cli_unknown_option("interp");
    }
    return CLI_OK;
}

/* One option c into a; returns 0, -1 after --help, or the exit code of a
 * usage error. */
static int parse_option(int c, interp_args *a)
{
    switch (c) {
    case 'o': a->output = optarg; break;
    case 'F':
        if (strcmp(optarg, "obj") && strcmp(optarg, "ply") && strcmp(optarg, "off"))
            return cli_usage_error("interp", "--format '%s': obj, ply or off", optarg);
        a->format = optarg;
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
    case 'A': a->align = 0; break;
    case 'L': a->plain = 1; break;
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
    case 'T': a->through = optarg; break;
    case 'w': a->weights_csv = optarg; break;
    case 't': a->ro.triangulate = 1; break;
    case 'q': a->quiet = 1; break;
    case 'h': fputs(interp_help, stdout); return -1;
    default: return parse_value(c, a);
    }
    return CLI_OK;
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
    int c;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "n:o:k:tqh", longopts)) != -1) {
        int code = parse_option(c, a);
        if (code)
            return code;
    }
    if (a->weights && a->weights_csv)
        return cli_usage_error("interp", "--weights and --weights-csv exclude each other");
    if (a->weights && a->frames_given && a->frames != 1)
        return cli_usage_error("interp", "--weights gives one frame; --frames %d contradicts it",
                               a->frames);
    if (a->weights_csv && a->frames_given)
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

/* One run of elsa interp: its inputs, the sequence and its outputs. */
typedef struct interp_run {
    const char *cmd;
    const interp_args *a;
    int K, path;
    char **inputs;
    elsa_context *ctx;
    elsa_interp_path *P;
    elsa_mesh_set *set;
    elsa_topology *topo;
    elsa_interp *s;
    double *Xf, *through;
    char *pattern;
    int made_folder; /* -o DIR created here: removed again when nothing was written */
    FILE *rep;
    char rep_tmp[4200];
    char first_out[4200], last_out[4200];
    int written;
    double seconds_write, t_start;
} interp_run;

static void json_summary(const interp_run *r, int n, double total)
{
    const interp_args *a = r->a;
    const elsa_topology *t = r->topo;
    const elsa_interp_totals *s = elsa_interp_sequence_totals(r->s);
    printf("{\n  \"inputs\": [");
    for (int k = 0; k < r->K; k++) {
        cli_json_string(stdout, r->inputs[k]);
        printf(k < r->K - 1 ? ", " : "]");
    }
    printf(",\n  \"V\": %d, \"E\": %d, \"F\": %d, \"closed\": %s,\n", t->V, t->E, t->F,
           t->n_boundary_edges ? "false" : "true");
    printf("  \"path\": \"%s\", \"mode\": \"%s\", \"keyframe_every\": %d, \"squared\": %s,\n",
           path_names[r->path], a->vertex ? "vertex" : "embed", a->keyframe_every,
           a->squared ? "true" : "false");
    printf("  \"frames\": %d, \"written\": %d, \"failed\": %d, \"not_converged\": %d, "
           "\"poor\": %d,\n", n, r->written, s->failed, s->not_converged, s->poor);
    printf("  \"max_rel\": %.9g, \"max_rel_frame\": %d, \"max_rms_rel\": %.9g, "
           "\"max_rms_rel_edge\": %.9g, \"max_closure_energy\": %.9g, \"flips\": %d,\n",
           s->max_rel, s->max_rel_frame, s->rms_rel, s->rms_rel_edge, s->closure_energy,
           s->flips);
    printf("  \"clamped_frames\": %d, \"clamped_faces\": %d,\n", s->clamped_frames,
           s->clamped_faces);
    printf("  \"max_outside\": %.6g, \"max_outside_frame\": %d, \"max_self_intersections\": "
           "%lld, \"input_intersections\": %lld, \"compromises\": %d,\n", s->outside,
           s->outside_frame, (long long)s->self_intersections,
           (long long)s->input_intersections, s->compromises);
    if (isfinite(s->volume_min))
        printf("  \"volume\": {\"min\": %.12g, \"max\": %.12g},\n", s->volume_min,
               s->volume_max);
    printf("  \"seconds\": {\"analysis\": %.6f, \"frames\": %.6f, \"write\": %.6f, "
           "\"total\": %.6f},\n", elsa_interp_seconds_analysis(r->s), s->seconds,
           r->seconds_write, total);
    printf("  \"first_output\": ");
    cli_json_string(stdout, r->first_out);
    printf(", \"last_output\": ");
    cli_json_string(stdout, r->last_out);
    printf("\n}\n");
}

static void text_summary(const interp_run *r, int n, double total)
{
    const interp_args *a = r->a;
    const elsa_topology *t = r->topo;
    const elsa_interp_totals *s = elsa_interp_sequence_totals(r->s);
    const int failed = s->failed;
    printf("elsa interp: %d of %d frames written (%s path, %s) of V %d E %d F %d: %s .. "
           "%s\n", r->written, n, path_names[r->path],
           a->vertex ? "vertex interpolation" : "embedded", t->V, t->E, t->F, r->first_out,
           r->last_out);
    if (!a->vertex && a->keyframe_every > 1)
        printf("  key frames every %d frames (and the last)\n", a->keyframe_every);
    printf("  against each frame's target lengths: max_rel %.4g%% (frame %d), rms_rel "
           "max %.4g%%, per-edge rel rms max %.4g%%\n", 100 * s->max_rel, s->max_rel_frame,
           100 * s->rms_rel, 100 * s->rms_rel_edge);
    printf("  closure energy max %.3g; flipped faces %d", s->closure_energy, s->flips);
    if (isfinite(s->volume_min))
        printf("; volume %.6g .. %.6g", s->volume_min, s->volume_max);
    printf("\n");
    if (s->outside >= 0)
        printf("  outside the inputs' bending range: max %.3g%% (frame %d); self-intersecting "
               "face pairs max %lld (inputs at most %lld); %d frame%s an elastic-shell "
               "compromise\n", 100 * s->outside, s->outside_frame,
               (long long)s->self_intersections, (long long)s->input_intersections,
               s->compromises, s->compromises == 1 ? "" : "s");
    if (s->clamped_frames)
        printf("  %d frames clamped (%d faces)\n", s->clamped_frames, s->clamped_faces);
    if (failed || s->not_converged || s->poor)
        printf("  %d frame%s failed, %d solve%s stopped before a stationary point, %d frame%s "
               "not usable\n", failed, failed == 1 ? "" : "s", s->not_converged,
               s->not_converged == 1 ? "" : "s", s->poor, s->poor == 1 ? "" : "s");
    printf("  time: analysis %.2f s, frames %.2f s (%.3f s/frame), writing %.2f s, total "
           "%.2f s\n", elsa_interp_seconds_analysis(r->s), s->seconds,
           s->seconds / (n > 0 ? n : 1), r->seconds_write, total);
}

/* The path kind from the options and K, or a usage error (exit code). */
static int choose_path(const interp_args *a, int K, int *path)
{
    const char *cmd = "interp";
    if (K < 1 || (K < 2 && !a->weights && !a->weights_csv))
        return cli_usage_error(cmd, "need at least two input meshes");
    int p = a->path;
    if (a->weights)
        p = PATH_SINGLE;
    else if (a->weights_csv)
        p = PATH_CSV;
    else if (p == PATH_AUTO)
        p = K == 2 ? PATH_LINEAR : K == 3 ? PATH_SPLINE : K == 4 ? PATH_BILINEAR : PATH_AUTO;
    const int need[] = {0, 2, 4, 3};
    if (p == PATH_AUTO)
        return cli_usage_error(cmd, "%d inputs: give --weights-csv or --weights (the "
                               "built-in paths take 2, 3 or 4 meshes)", K);
    if (p <= PATH_SPLINE && need[p] != K)
        return cli_usage_error(cmd, "the %s path takes %d meshes, not %d", path_names[p],
                               need[p], K);
    if (p == PATH_SINGLE && a->n_weights != K)
        return cli_usage_error(cmd, "--weights has %d value%s for %d input meshes",
                               a->n_weights, a->n_weights == 1 ? "" : "s", K);
    if (cli_pattern_kind(a->output) < 0)
        return cli_usage_error(cmd, "-o '%s': a pattern needs exactly one %%d or %%0Nd "
                               "(N 1..9), such as %%04d (write %%%% for a literal %%)",
                               a->output);
    *path = p;
    return CLI_OK;
}

/* An elsa status of the library as the exit code: its usage errors are the
 * command line's. */
static int library_fail(const interp_run *r)
{
    return elsa_context_status(r->ctx) == ELSA_EUSAGE
               ? cli_usage_error(r->cmd, "%s", elsa_context_message(r->ctx))
               : cli_fail(r->cmd, r->ctx);
}

/* The weights of every frame (usage errors before any file is read). */
static int make_path(interp_run *r)
{
    const interp_args *a = r->a;
    int rc = ELSA_OK;
    switch (r->path) {
    case PATH_LINEAR:
        if (a->frames < 2 && (a->t0 != a->t1))
            return cli_usage_error(r->cmd, "--frames %d: a linear path needs at least 2 "
                                   "frames", a->frames);
        rc = elsa_interp_path_linear(r->ctx, a->frames, a->t0, a->t1, &r->P);
        break;
    case PATH_BILINEAR:
        rc = elsa_interp_path_bilinear(r->ctx, a->frames, a->cu, a->cv, a->radius,
                                       a->phase * M_PI / 180, &r->P);
        break;
    case PATH_SPLINE: {
        int m = 0;
        if (parse_through(a->through ? a->through : "0.8,0.1,0.1;0.1,0.8,0.1;0.1,0.1,0.8",
                          &r->through, &m))
            return cli_usage_error(r->cmd, "--through '%s': need \"w1,w2,w3;w1,w2,w3;...\"",
                                   a->through);
        rc = elsa_interp_path_spline(r->ctx, a->frames, m, r->through, &r->P);
        break;
    }
    case PATH_SINGLE:
        rc = elsa_interp_path_alloc(r->ctx, 1, r->K, &r->P);
        if (!rc) {
            memcpy(r->P->w, a->weights, sizeof(double) * (size_t)r->K);
            rc = elsa_interp_path_check(r->ctx, r->P, 1e-9);
        }
        break;
    default:
        rc = elsa_interp_path_csv(r->ctx, a->weights_csv, r->K, &r->P);
        break;
    }
    return rc ? library_fail(r) : CLI_OK;
}

/* -o as a file pattern: as given, or OUT/out_%04d.FMT for a folder (made
 * when absent). */
static int output_pattern(interp_run *r)
{
    const interp_args *a = r->a;
    const int n = r->P->n;
    size_t plen = strlen(a->output) + 64;
    r->pattern = malloc(plen);
    if (!r->pattern)
        return cli_error(r->cmd, CLI_IO, "out of memory");
    if (cli_pattern_kind(a->output) == 1 || (n == 1 && elsa_mesh_file_supported(a->output))) {
        snprintf(r->pattern, plen, "%s", a->output); /* a single file: printed as is */
        return CLI_OK;
    }
    if (elsa_mesh_file_supported(a->output))
        return cli_usage_error(r->cmd, "-o '%s' names one file, but there are %d frames: give "
                               "a pattern such as out_%%04d.obj or a folder", a->output, n);
    struct stat st;
    if (stat(a->output, &st) != 0) {
        if (mkdir(a->output, 0777) != 0)
            return cli_error(r->cmd, CLI_IO, "%s: cannot create the folder: %s", a->output,
                             strerror(errno));
        r->made_folder = 1;
    } else if (!S_ISDIR(st.st_mode)) {
        return cli_usage_error(r->cmd, "-o '%s' exists and is not a folder; for a sequence "
                               "give a pattern such as out_%%04d.obj", a->output);
    }
    size_t len = strlen(a->output);
    snprintf(r->pattern, plen, "%s%sout_%%04d.%s", a->output,
             len && a->output[len - 1] == '/' ? "" : "/", a->format);
    return CLI_OK;
}

/* The outputs' names against the inputs. */
static int check_outputs(interp_run *r)
{
    int code = output_pattern(r);
    if (code)
        return code;
    cli_pattern_name(r->first_out, sizeof r->first_out, r->pattern, 0);
    if (!elsa_mesh_file_supported(r->first_out))
        return cli_usage_error(r->cmd, "-o '%s': unknown mesh extension (use .obj, .ply, .off "
                               "or .stl)", r->first_out);
    return check_files(r->a, r->K, r->inputs, r->pattern, r->P->n);
}

/* The inputs (one connectivity), their topology and the sequence object. */
static int setup(interp_run *r)
{
    const interp_args *a = r->a;
    if (cli_read_mesh_set(r->ctx, r->K, r->inputs, &a->ro, &r->set))
        return cli_fail(r->cmd, r->ctx);
    const elsa_mesh *m0 = r->set->mesh[0];
    if (elsa_topology_alloc(r->ctx, m0->V, m0->F, m0->faces, &r->topo)) {
        elsa_error_prefix(r->ctx, "%s: ", r->inputs[0]);
        return cli_fail(r->cmd, r->ctx);
    }
    elsa_interp_options o = elsa_interp_options_default();
    o.mode = a->vertex ? ELSA_INTERP_VERTEX : ELSA_INTERP_EMBED;
    o.squared = a->squared;
    o.keyframe_every = a->keyframe_every;
    o.warm = a->warm;
    o.clamp = a->clamp;
    o.clamp_margin = a->margin;
    o.align = a->align;
    o.plausible = !a->plain;
    o.target.outside_margin = a->outside_margin;
    o.target.outside_max = a->outside_max;
    if (elsa_interp_alloc(r->ctx, r->topo, r->K, r->set->X, &o, &r->s))
        return cli_fail(r->cmd, r->ctx);
    r->Xf = malloc(sizeof(double) * 3 * (size_t)r->topo->V);
    if (!r->Xf)
        return cli_error(r->cmd, CLI_IO, "out of memory");
    return CLI_OK;
}

/* Every frame's targets first: a refused extrapolation writes nothing. */
static int check_targets(interp_run *r)
{
    if (elsa_interp_check_path(r->ctx, r->s, r->P))
        return library_fail(r);
    const elsa_interp_totals *T = elsa_interp_sequence_totals(r->s);
    if (T->first_clamped >= 0)
        fprintf(stderr, "elsa interp: warning: %d frame%s with targets outside the triangle "
                "inequalities (first: frame %d: %s); %d face%s clamped in all\n",
                T->clamped_frames, T->clamped_frames == 1 ? "" : "s", T->first_clamped,
                T->first_warning, T->clamped_faces, T->clamped_faces == 1 ? "" : "s");
    if (elsa_interp_start(r->ctx, r->s, r->P))
        return cli_fail(r->cmd, r->ctx);
    return CLI_OK;
}

/* --report: a temporary file with the header, renamed at the end. */
static int report_open(interp_run *r)
{
    const interp_args *a = r->a;
    if (!a->report)
        return CLI_OK;
    snprintf(r->rep_tmp, sizeof r->rep_tmp, "%s.tmp-XXXXXX", a->report);
    int fd = elsa_file_temp(r->rep_tmp);
    r->rep = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!r->rep) {
        int code = cli_error(r->cmd, CLI_IO, "%s: cannot create: %s", a->report,
                             strerror(errno));
        r->rep_tmp[0] = '\0';
        return code;
    }
    fprintf(r->rep, "frame");
    for (int k = 0; k < r->K; k++)
        fprintf(r->rep, ",w%d", k + 1);
    fprintf(r->rep, ",kind,closure_energy,rms_rel,max_rel,rms_rel_edge,max_rel_edge,flips,"
                    "volume,bad_faces,clamped_faces,converged,iterations,retried,outside,"
                    "self_intersections,compromise,usable,seconds,file\n");
    return CLI_OK;
}

static void report_row(interp_run *r, int i, const elsa_interp_frame *fr, const char *name)
{
    static const char *kinds[] = {"key", "fill", "vertex"};
    FILE *rep = r->rep;
    fprintf(rep, "%d", i);
    for (int k = 0; k < r->K; k++)
        fprintf(rep, ",%.17g", r->P->w[(size_t)i * r->K + k]);
    fprintf(rep, ",%s,%.9g,%.9g,%.9g,%.9g,%d,%d,%.12g,%d,%d,%d,%d,%d,%.9g,%lld,%d,%d,"
            "%.6f,", kinds[fr->kind], fr->closure_energy, fr->rms_rel, fr->max_rel,
            fr->rms_rel_edge, fr->max_rel_edge, fr->flipped, fr->volume, fr->bad_faces,
            fr->clamped_faces, fr->converged, fr->iterations, fr->retried, fr->outside,
            (long long)fr->self_intersections, fr->compromise, fr->usable, fr->seconds);
    cli_csv_field(rep, name);
    fputc('\n', rep);
}

static int report_close(interp_run *r)
{
    if (!r->rep)
        return CLI_OK;
    int bad = ferror(r->rep);
    bad |= fclose(r->rep) != 0;
    r->rep = NULL;
    if (bad || rename(r->rep_tmp, r->a->report) != 0)
        return cli_error(r->cmd, CLI_IO, "%s: cannot write: %s", r->a->report,
                         strerror(errno));
    r->rep_tmp[0] = '\0';
    return CLI_OK;
}

enum { FRAME_WRITE, FRAME_SKIP, FRAME_STOP };

/* What becomes of frame i (next's status rc): written, skipped (a solve
 * broke down), or the sequence stops (--strict, or another error; *code). */
static int frame_verdict(interp_run *r, int i, int rc, const elsa_interp_frame *fr, int *code)
{
    const int strict = r->a->strict;
    if (rc) {
        if (rc != ELSA_ENUMERIC) {
            *code = cli_fail(r->cmd, r->ctx);
            return FRAME_STOP;
        }
        fprintf(stderr, "elsa interp: %s\n", elsa_context_message(r->ctx));
        if (strict)
            return FRAME_STOP;
        elsa_context_clear(r->ctx);
        return FRAME_SKIP;
    }
    if (!strict || fr->kind != ELSA_FRAME_KEY || (fr->converged && fr->usable))
        return FRAME_WRITE;
    if (!fr->converged)
        fprintf(stderr,
                "elsa interp: frame %d: the closure solve stopped (%s) at energy "
                "%.3g; not written (--strict)\n",
                i, elsa_embed_stop_reason_name(fr->stop), fr->closure_energy);
    else /* converged, but no realisation: far off its lengths, crumpled or
          * self-intersecting (flips count against the previous frame: a real
          * motion may make them, so they are no verdict) */
        fprintf(stderr, "elsa interp: frame %d %s; not written (--strict)\n", i,
                fr->unusable);
    elsa_interp_withhold(r->ctx, r->s);
    return FRAME_STOP;
}

/* Makes, writes and reports every frame. */
static int run_frames(interp_run *r)
{
    const int n = r->P->n;
    elsa_mesh out = {r->topo->V, r->topo->F, r->Xf, r->set->mesh[0]->faces};
    cli_progress prog;
    cli_progress_start(&prog, "interp", n, r->a->quiet);
    int code = CLI_OK;
    for (int i = 0; i < n; i++) {
        elsa_interp_frame fr;
        char name[4200];
        cli_pattern_name(name, sizeof name, r->pattern, i);
        cli_progress_note(&prog, i, "frame %s", name);
        int rc = elsa_interp_next(r->ctx, r->s, r->Xf, NULL, &fr);
        int verdict = frame_verdict(r, i, rc, &fr, &code);
        if (verdict == FRAME_STOP)
            break;
        if (verdict == FRAME_SKIP)
            continue;
        double tw = elsa_now();
        if (elsa_mesh_write(r->ctx, name, &out, NULL)) {
            code = cli_fail(r->cmd, r->ctx);
            break;
        }
        r->seconds_write += elsa_now() - tw;
        r->written++;
        snprintf(r->last_out, sizeof r->last_out, "%s", name);
        if (r->rep)
            report_row(r, i, &fr, name);
        cli_progress_step(&prog, i + 1);
    }
    cli_progress_end(&prog);
    return code ? code : report_close(r);
}

/* The summary, the warning about frames not usable, and the exit code. */
static int report(const interp_run *r)
{
    const interp_args *a = r->a;
    const elsa_interp_totals *T = elsa_interp_sequence_totals(r->s);
    const int n = r->P->n;
    double total = elsa_now() - r->t_start;
    if (a->json)
        json_summary(r, n, total);
    else if (!a->quiet)
        text_summary(r, n, total);
    if (T->poor && !a->strict)
        fprintf(stderr, "elsa interp: %d frame%s not usable (the first: %s); written anyway\n",
                T->poor, T->poor == 1 ? "" : "s", T->first_poor);
    return T->failed || T->not_converged || T->poor ? CLI_NUMERIC : CLI_OK;
}

static void interp_run_free(interp_run *r)
{
    if (r->rep)
        fclose(r->rep);
    if (r->rep_tmp[0])
        remove(r->rep_tmp);
    elsa_interp_free(&r->s);
    elsa_topology_free(&r->topo);
    elsa_mesh_set_free(&r->set);
    free(r->Xf);
    free(r->through);
    free(r->pattern);
    if (r->made_folder)
        rmdir(r->a->output); /* only when empty: nothing was written into it */
    elsa_interp_path_free(&r->P);
    elsa_context_free(&r->ctx);
}

static void args_default(interp_args *a)
{
    memset(a, 0, sizeof *a);
    a->frames = 10;
    a->keyframe_every = 1;
    a->warm = ELSA_WARM_PREDICT;
    a->align = 1;
    a->margin = 1e-3;
    a->outside_margin = ELSA_OUTSIDE_MARGIN;
    a->outside_max = elsa_embed_target_options_default().outside_max;
    a->t0 = 0;
    a->t1 = 1;
    a->cu = a->cv = 0.5;
    a->radius = 0.5;
    a->format = "obj";
    a->ro = elsa_mesh_file_read_options_default();
}

int elsa_cmd_interp(int argc, char **argv)
{
    interp_args a;
    args_default(&a);
    interp_run r;
    memset(&r, 0, sizeof r);
    r.cmd = "interp";
    r.a = &a;
    int code = parse(argc, argv, &a);
    if (!code) {
        r.K = argc - optind;
        r.inputs = argv + optind;
        code = choose_path(&a, r.K, &r.path);
    }
    if (!code && !(r.ctx = elsa_context_alloc()))
        code = cli_error(r.cmd, CLI_IO, "out of memory");
    if (!code) {
        r.t_start = elsa_now();
        if (!(code = make_path(&r)) && !(code = check_outputs(&r)) && !(code = setup(&r)) &&
            !(code = check_targets(&r)) && !(code = report_open(&r)) &&
            !(code = run_frames(&r)))
            code = report(&r);
    }
    interp_run_free(&r);
    free(a.weights);
    return code < 0 ? CLI_OK : code;
}
