/* elsa embed: any edge-length vector back to a mesh. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *embed_help =
    "usage: elsa embed [options] MESH [MESH...] -o OUT\n\n"
    "A MESH is a mesh file (OBJ, OFF, PLY, STL) or a row of a store, STORE.h5:NAME\n"
    "or STORE.h5:#ROW (0-based), as for elsa interp.\n\n"
    "Realises target edge lengths as a mesh: a Gauss-Newton solve for the bending\n"
    "angles that close every vertex figure (and, on meshes with holes or handles,\n"
    "every loop around them), two sparse linear solves for frames and positions,\n"
    "a rigid alignment to the reference (the first mesh, or with --weights the\n"
    "same combination of the aligned meshes' positions), and (when the lengths\n"
    "are not met to 1e-3) a polish of the positions.\n"
    "A combination of several MESHes is embedded as a statistical target of them\n"
    "(embed/target.h): the solve starts from the angles that come nearest to\n"
    "closing (the combined ones, or one mesh's own), and where the lengths cannot\n"
    "be met an elastic-shell compromise (lengths plus bending toward the combined\n"
    "angles) keeps the surface from crumpling; the result is judged by the MESHes'\n"
    "range of bending angles ('outside') and their self-intersections.  Prints\n"
    "the quality: closure energy, edge-length errors, outside, self-intersections,\n"
    "iterations and the time of each stage.\n\n"
    "targets:\n"
    "  -l, --lengths FILE   one length per line, in edge order (edge k = (a, b),\n"
    "                       a < b, sorted); the first MESH gives the connectivity,\n"
    "                       the reference and (unless --angles) the initial angles\n"
    "  -w, --weights W,...  without --lengths: the weighted combination of the\n"
    "                       MESHes' lengths and bending angles (default: equal\n"
    "                       weights; they must sum to 1)\n"
    "      --squared        combine squared lengths instead\n"
    "      --plain          embed a combination with the plain embedder (no starts\n"
    "                       from the MESHes, no compromise, not judged by them)\n"
    "      --report-faces FILE  per-face CSV (face, length_error, outside,\n"
    "                       intersecting) for 'elsa render --scalar FILE --column'\n"
    "      --outside-margin RAD  widening of the MESHes' bending range (0.3)\n"
    "      --outside-max F  more than this fraction of edges outside is not usable\n"
    "                       (default 0.02)\n"
    "initial guess:\n"
    "  -a, --angles FILE    initial bending angles, one per line in edge order\n"
    "                       (nan on boundary edges only; radians, at most 1000)\n"
    "solver:\n"
    "      --solver NAME    gauss-newton (default) or lbfgs (the paper's method)\n"
    "      --max-iterations N  Gauss-Newton iterations (default 100; L-BFGS 50x)\n"
    "      --energy-tol X   stop at closure energy X (default 1e-24)\n"
    "      --polish MODE    auto (default: when max_rel > 1e-3, until it is\n"
    "                       below 1e-4), on (always, to the end), off\n"
    "      --repair N       up to N local repairs when the solve stalls above\n"
    "                       --energy-tol (default 0): smooth the reconstruction\n"
    "                       where the closure residual is and solve again; for\n"
    "                       lengths known to be realisable (a mesh's own, from a\n"
    "                       noisy guess), where a fine, nearly flat mesh can stall\n"
    "                       in a local minimum\n"
    "output:\n"
    "  -o, --output FILE    the mesh (.obj, .off, .ply, .stl)\n"
    "      --angles-out FILE  the output mesh's bending angles, one per line\n"
    "      --json           the report as JSON on stdout\n"
    "      --strict         do not write the mesh when it is not usable\n"
    "  -t, --triangulate    split polygons of the input meshes into fans\n"
    "      --progress       a line per step on stderr with the elapsed time\n"
    "                       (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet          no report on stdout (errors still go to stderr)\n"
    "  -h, --help           this text\n\n"
    "exit status: 0 ok, 1 usage, 2 bad input (wrong length count, non-positive or\n"
    "NaN lengths, violated triangle inequality, meshes of different\n"
    "connectivity), 3 the embedding is not usable: the solve did not converge, an\n"
    "edge is off by more than 50%, or (a combination) it bends more than\n"
    "--outside-max of its edges outside the MESHes' range or intersects itself\n"
    "more than any of them (the mesh is still written with its errors reported,\n"
    "unless --strict), 4 I/O failure.\n";

typedef struct embed_args {
    const char *lengths, *angles, *output, *angles_out, *solver, *faces;
    double *weights;
    int n_weights, squared, json, strict, quiet, max_iterations, polish, repair, plain;
    double energy_tol;
    elsa_mesh_file_read_options ro;
    elsa_embed_target_options target;
} embed_args;

/* One option c (its argument in optarg) into a; returns 0, -1 after --help,
 * or the exit code of a usage error. */
static int parse_option(int c, embed_args *a)
{
    char *end;
    double v;
    switch (c) {
    case 'l': a->lengths = optarg; break;
    case 'w':
        free(a->weights);
        a->n_weights = cli_parse_doubles("embed", optarg, &a->weights);
        if (a->n_weights < 0)
            return CLI_USAGE;
        break;
    case 'S': a->squared = 1; break;
    case 'a': a->angles = optarg; break;
    case 's':
        if (strcmp(optarg, "gauss-newton") && strcmp(optarg, "lbfgs"))
            return cli_usage_error("embed", "--solver must be gauss-newton or lbfgs, not '%s'",
                                   optarg);
        a->solver = optarg;
        break;
    case 'm':
        a->max_iterations = (int)strtol(optarg, &end, 10);
        if (*end || a->max_iterations < 1)
            return cli_usage_error("embed", "--max-iterations needs a positive integer");
        break;
    case 'e':
        a->energy_tol = strtod(optarg, &end);
        if (*end || !(a->energy_tol >= 0))
            return cli_usage_error("embed", "--energy-tol needs a number >= 0");
        break;
    case 'p':
        if (!strcmp(optarg, "auto"))
            a->polish = ELSA_POLISH_AUTO;
        else if (!strcmp(optarg, "on"))
            a->polish = ELSA_POLISH_ON;
        else if (!strcmp(optarg, "off"))
            a->polish = ELSA_POLISH_OFF;
        else
            return cli_usage_error("embed", "--polish must be auto, on or off");
        break;
    case 'R':
        a->repair = (int)strtol(optarg, &end, 10);
        if (*end || !*optarg || a->repair < 0 || a->repair > 100)
            return cli_usage_error("embed", "--repair needs an integer from 0 to 100");
        break;
    case 'o': a->output = optarg; break;
    case 'A': a->angles_out = optarg; break;
    case 'j': a->json = 1; break;
    case 'x': a->strict = 1; break;
    case 't': a->ro.triangulate = 1; break;
    case 'q': a->quiet = 1; break;
    case 'h': fputs(embed_help, stdout); return -1;
    case 'P': a->plain = 1; break;
    case 'F': a->faces = optarg; break;
    case 'M':
        v = strtod(optarg, &end);
        if (end == optarg || *end || !(v >= 0 && v <= 3.15))
            return cli_usage_error("embed", "--outside-margin '%s': need radians in 0..3.15",
                                   optarg);
        a->target.outside_margin = v;
        break;
    case 'X':
        v = strtod(optarg, &end);
        if (end == optarg || *end || !(v >= 0 && v <= 1))
            return cli_usage_error("embed", "--outside-max '%s': need a fraction in 0..1",
                                   optarg);
        a->target.outside_max = v;
        break;
    default: return cli_unknown_option("embed");
    }
    return CLI_OK;
}

/* The arguments against each other, the inputs against the outputs. */
static int check_args(int argc, char **argv, const embed_args *a)
{
    int nm = argc - optind;
    if (nm < 1)
        return cli_usage_error("embed", "no mesh given");
    if (!a->output)
        return cli_usage_error("embed", "no output given (-o FILE)");
    if (!elsa_mesh_file_supported(a->output))
        return cli_usage_error("embed", "'%s': unknown mesh format (use .obj, .off, .ply or .stl)",
                               a->output);
    if (!a->lengths && nm < 2)
        return cli_usage_error("embed", "give target lengths (--lengths FILE) or two or more "
                               "meshes to combine");
    if (a->lengths && a->weights)
        return cli_usage_error("embed", "--weights combines meshes; it does not go with --lengths");
    if (a->weights && a->n_weights != nm)
        return cli_usage_error("embed", "%d weight%s for %d meshes", a->n_weights,
                               a->n_weights == 1 ? "" : "s", nm);
    if (a->faces && (a->lengths || a->plain))
        return cli_usage_error("embed", "--report-faces describes a combination of MESHes "
                               "(without --lengths or --plain)");
    const char **in = malloc(sizeof *in * ((size_t)nm + 2));
    const char *out[3] = {a->output, a->angles_out, a->faces};
    if (!in)
        return cli_error("embed", CLI_IO, "out of memory");
    int n_in = 0;
    for (int k = optind; k < argc; k++)
        in[n_in++] = argv[k];
    in[n_in++] = a->lengths;
    in[n_in++] = a->angles;
    int code = cli_check_outputs("embed", in, n_in, out, 3);
    free(in);
    return code;
}

static int parse(int argc, char **argv, embed_args *a)
{
    static const struct option longopts[] = {
        {"lengths", required_argument, NULL, 'l'}, {"weights", required_argument, NULL, 'w'},
        {"squared", no_argument, NULL, 'S'},       {"angles", required_argument, NULL, 'a'},
        {"solver", required_argument, NULL, 's'},  {"max-iterations", required_argument, NULL, 'm'},
        {"energy-tol", required_argument, NULL, 'e'}, {"polish", required_argument, NULL, 'p'},
        {"repair", required_argument, NULL, 'R'},
        {"output", required_argument, NULL, 'o'},  {"angles-out", required_argument, NULL, 'A'},
        {"json", no_argument, NULL, 'j'},          {"strict", no_argument, NULL, 'x'},
        {"triangulate", no_argument, NULL, 't'},   {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},          {"plain", no_argument, NULL, 'P'},
        {"report-faces", required_argument, NULL, 'F'},
        {"outside-margin", required_argument, NULL, 'M'},
        {"outside-max", required_argument, NULL, 'X'}, {NULL, 0, NULL, 0}};
    int c;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "l:w:a:o:tqh", longopts)) != -1) {
        int code = parse_option(c, a);
        if (code)
            return code;
    }
    return check_args(argc, argv, a);
}

static void print_json(const embed_args *a, const elsa_topology *t, const elsa_embed_result *r)
{
    const elsa_embed_dihedral_report *d = &r->dihedral;
    printf("{\"output\": ");
    cli_json_string(stdout, a->output);
    printf(", \"V\": %d, \"E\": %d, \"F\": %d, \"solver\": \"%s\", \"iterations\": %d, "
           "\"factorizations\": %d, \"halvings\": %d, \"evaluations\": %d, \"stop\": \"%s\", "
           "\"converged\": %s, "
           "\"closure_energy_initial\": %.6g, \"closure_energy\": %.6g, "
           "\"closure_energy_final\": %.6g, \"loops\": %d, \"holonomy\": %.6g, "
           "\"rms_rel\": %.6g, \"max_rel\": %.6g, "
           "\"max_rel_edge\": %d, \"rms_rel_edge\": %.6g, \"flipped\": %d, \"outside\": %.6g, "
           "\"outside_edges\": %d, \"self_intersections\": %lld, \"input_intersections\": %lld, "
           "\"plausible\": %s, \"usable\": %s, \"compromise\": %s, \"polished\": %s, "
           "\"polish_from_reference\": %s, \"polish_iterations\": %d, "
           "\"repairs\": %d, \"repair_iterations\": %d, \"closure_energy_unrepaired\": %.6g, "
           "\"seconds\": {\"analysis\": %.6f, \"dihedral\": %.6f, "
           "\"frames\": %.6f, \"positions\": %.6f, \"polish\": %.6f, \"total\": %.6f}, "
           "\"time_to_1e-6\": %.6f, \"time_to_1e-12\": %.6f}\n",
           t->V, t->E, t->F, a->solver, d->iterations, d->factorizations, d->halvings,
           d->evaluations, elsa_embed_stop_reason_name(d->stop), r->converged ? "true" : "false",
           d->energy_initial, r->closure_energy, r->closure_energy_final, d->loops, d->holonomy,
           r->rms_rel, r->max_rel, r->max_rel_edge, r->rms_rel_edge, r->flipped, r->outside,
           r->outside_edges, (long long)r->self_intersections, (long long)r->example_intersections,
           r->plausible ? "true" : "false", elsa_embed_result_usable(r, NULL, 0) ? "true" : "false",
           r->compromise ? "true" : "false", r->polished ? "true" : "false",
           r->polish_from_reference ? "true" : "false", r->polish.iterations, r->repairs,
           r->repair_iterations, r->closure_energy_unrepaired, r->seconds_analysis,
           r->seconds_dihedral, r->seconds_frames, r->seconds_positions, r->seconds_polish,
           r->seconds_total + r->seconds_analysis, d->time_to_1e6, d->time_to_1e12);
}

static void print_text(const embed_args *a, const elsa_topology *t, const elsa_embed_result *r)
{
    const elsa_embed_dihedral_report *d = &r->dihedral;
    printf("%s: V %d  E %d  F %d\n", a->output, t->V, t->E, t->F);
    const char *verdict = !r->converged ? ", NOT converged"
                          : r->compromise ? ", not closing: the lengths of the combination are "
                                            "not realisable there"
                          : r->closure_energy > 1e-12
                              ? ", stationary: the lengths are not met exactly -- a "
                                "least-squares compromise if they are not realisable, else a "
                                "local minimum (try --repair N)"
                              : ", converged";
    printf("  dihedral (%s): %d iteration%s (%d halved), %d factorization%s, closure energy %.3g "
           "-> %.3g (stop: %s%s)\n",
           a->solver, d->iterations, d->iterations == 1 ? "" : "s", d->halvings, d->factorizations,
           d->factorizations == 1 ? "" : "s", d->energy_initial, r->closure_energy,
           elsa_embed_stop_reason_name(d->stop), verdict);
    if (a->repair > 0 && (r->repairs > 0 || r->repair_iterations > 0))
        printf("  repairs: %d kept (%d more iterations), closure energy %.3g before them\n",
               r->repairs, r->repair_iterations, r->closure_energy_unrepaired);
    if (d->loops > 0)
        printf("  holonomy of %d loops around holes and handles %.3g (included above)\n", d->loops,
               d->holonomy);
    printf("  lengths: rms_rel %.3g  max_rel %.3g (edge %d)  per-edge rms %.3g\n", r->rms_rel,
           r->max_rel, r->max_rel_edge, r->rms_rel_edge);
    if (r->outside >= 0)
        printf("  plausibility: outside %.3g%% (%d edge%s bent beyond the inputs' range + %g rad), "
               "%lld self-intersecting face pair%s (inputs at most %lld)%s\n", 100 * r->outside,
               r->outside_edges, r->outside_edges == 1 ? "" : "s", a->target.outside_margin,
               (long long)r->self_intersections, r->self_intersections == 1 ? "" : "s",
               (long long)r->example_intersections,
               r->compromise ? "; an elastic-shell compromise" : "");
    if (r->compromise)
        printf("  compromise: elastic shell, %d step%s, last bending weight %g, max_rel %.3g -> "
               "%.3g\n", r->shell_iterations, r->shell_iterations == 1 ? "" : "s",
               r->bending_weight, r->max_rel_unpolished, r->max_rel);
    else if (r->polished)
        printf("  polish: %d step%s%s, max_rel %.3g -> %.3g\n", r->polish.iterations,
               r->polish.iterations == 1 ? "" : "s",
               r->polish_from_reference ? " from the reference mesh (it fit the lengths better "
                                          "than the reconstruction)" : "",
               r->max_rel_unpolished, r->max_rel);
    printf("  closure energy of the output mesh %.3g\n", r->closure_energy_final);
    printf("  time: analysis %.3fs  dihedral %.3fs  frames %.3fs  positions %.3fs  %s %.3fs  "
           "total %.3fs\n", r->seconds_analysis, r->seconds_dihedral, r->seconds_frames,
           r->seconds_positions, r->compromise ? "compromise" : "polish", r->seconds_polish,
           r->seconds_total + r->seconds_analysis);
}


static void print_report(const embed_args *a, const elsa_topology *t, const elsa_embed_result *r)
{
    if (a->json)
        print_json(a, t, r);
    else
        print_text(a, t, r);
}

/* What the embedding starts from: the MESHes (one connectivity), their
 * topology, the target lengths and initial angles (E each), the reference
 * positions and, for a combination, the MESHes as examples. */
typedef struct embed_inputs {
    elsa_mesh_set *set;
    elsa_topology *t;
    double *L, *beta;
    double *Xref;              /* V x 3: the blend of a combination, else NULL */
    elsa_embed_examples *in;   /* a combination, unless --plain; else NULL */
} embed_inputs;

static void embed_inputs_free(embed_inputs *e)
{
    elsa_mesh_set_free(&e->set);
    elsa_topology_free(&e->t);
    elsa_embed_examples_free(&e->in);
    free(e->L);
    free(e->beta);
    free(e->Xref);
    memset(e, 0, sizeof *e);
}

/* The reference positions: the first mesh, or the blend of a combination. */
static const double *embed_reference(const embed_inputs *e)
{
    return e->Xref ? e->Xref : e->set->X[0];
}

/* A vector of E values from file into v, named by what (lengths, angles). */
static int read_edge_vector(elsa_context *ctx, const char *file, const char *what,
                            const char *mesh, int32_t E, double *v)
{
    double *r = NULL;
    int64_t n = 0;
    int rc = cli_read_vector(ctx, file, &r, &n);
    if (!rc && n != E)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: %lld %s%s, but %s has %d edges", file,
                        (long long)n, what, n == 1 ? "" : "s", mesh, E);
    if (!rc)
        memcpy(v, r, sizeof(double) * (size_t)E);
    free(r);
    return rc;
}

/* --angles: NaN marks a boundary edge (as `elsa export --bending` writes
 * it); an interior edge needs an angle, and one beyond 1000 rad has no
 * precision left to wrap. */
static int read_angles(elsa_context *ctx, const char *file, const char *mesh,
                       const elsa_topology *t, double *beta)
{
    double *v = malloc(sizeof(double) * (size_t)t->E);
    int rc = v ? read_edge_vector(ctx, file, "angle", mesh, t->E, v)
               : elsa_error(ctx, ELSA_ENOMEM, "out of memory");
    for (int32_t e = 0; !rc && e < t->E; e++)
        if (elsa_topology_edge_interior(t, e) && !(fabs(v[e]) <= 1000))
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: value %d (interior edge %d): angle %g %s",
                            file, e + 1, e, v[e],
                            isnan(v[e]) ? "missing (NaN marks boundary edges only)"
                                        : "beyond +-1000 rad");
    if (!rc)
        memcpy(beta, v, sizeof(double) * (size_t)t->E);
    free(v);
    return rc;
}

/* The targets of a combination of the MESHes (interp/combine.h): lengths,
 * angles and the blend of their positions, the better polish start. */
static int combination_targets(elsa_context *ctx, const embed_args *a, embed_inputs *e)
{
    const elsa_mesh_set *set = e->set;
    e->Xref = malloc(sizeof(double) * 3 * (size_t)e->t->V);
    if (!e->Xref)
        return elsa_error(ctx, ELSA_ENOMEM, "out of memory");
    int rc = elsa_interp_combine_meshes(ctx, e->t, set->K, set->X, a->weights, a->squared, e->L,
                                        e->beta, e->Xref);
    if (rc == ELSA_EUSAGE)
        rc = elsa_error_prefix(ctx, "--weights: ");
    return rc;
}

/* Reads the MESHes and forms the targets: --lengths (with the first mesh's
 * angles) or the combination of the MESHes, then --angles over either. */
static int embed_inputs_read(elsa_context *ctx, const embed_args *a, char **files, int nm,
                             embed_inputs *e)
{
    int rc = cli_read_mesh_set(ctx, a->lengths ? 1 : nm, files, &a->ro, &e->set);
    const elsa_mesh *m0 = rc ? NULL : e->set->mesh[0];
    if (!rc && elsa_topology_alloc(ctx, m0->V, m0->F, m0->faces, &e->t))
        rc = elsa_error_prefix(ctx, "%s: ", files[0]);
    if (!rc && !a->lengths && !a->plain) /* the MESHes as examples, before alignment */
        rc = elsa_embed_examples_alloc(ctx, e->t, nm, e->set->X, 1, &e->in);
    if (!rc) {
        e->L = malloc(sizeof(double) * (size_t)e->t->E);
        e->beta = malloc(sizeof(double) * (size_t)e->t->E);
        if (!e->L || !e->beta)
            rc = elsa_error(ctx, ELSA_ENOMEM, "out of memory");
    }
    if (!rc && a->lengths) {
        elsa_mesh_bending_angles(e->t, m0->X, e->beta);
        rc = read_edge_vector(ctx, a->lengths, "length", files[0], e->t->E, e->L);
    } else if (!rc)
        rc = combination_targets(ctx, a, e);
    if (!rc && a->angles)
        rc = read_angles(ctx, a->angles, files[0], e->t, e->beta);
    return rc;
}

/* A combination of the inputs in, embedded as their target (embed/target.h)
 * with bending targets beta (in/out: the output's angles on return). */
static int embed_combination(elsa_context *ctx, const embed_args *a, const elsa_topology *t,
                             const double *L, double *beta, const double *Xref,
                             const elsa_embed_options *o, const elsa_embed_examples *in,
                             double *X, elsa_embed_result *r)
{
    elsa_embed_plan *emb = NULL;
    elsa_embed_target T;
    elsa_embed_examples_target(in, L, beta, Xref, &T);
    int rc = elsa_embed_plan_alloc(ctx, t, o, &emb);
    if (!rc)
        rc = elsa_embed_plan_embed_target(ctx, emb, &T, &a->target, X, r);
    if (!rc)
        elsa_mesh_bending_angles(t, X, beta);
    elsa_embed_plan_free(&emb);
    return rc;
}

static elsa_embed_options embed_options(const embed_args *a)
{
    elsa_embed_options o = elsa_embed_options_default();
    o.dihedral.method = strcmp(a->solver, "lbfgs") ? ELSA_DIHEDRAL_GAUSS_NEWTON
                                                   : ELSA_DIHEDRAL_LBFGS;
    if (a->max_iterations)
        o.dihedral.max_iterations = a->max_iterations;
    if (a->energy_tol >= 0)
        o.dihedral.energy_tol = a->energy_tol;
    o.polish_mode = a->polish;
    o.repair_rounds = a->repair;
    if (a->polish == ELSA_POLISH_ON)
        o.polish.max_rel_target = 0; /* asked for: polish to the end */
    return o;
}

/* Embeds the targets of e into out (a copy of the first mesh, positions
 * replaced), with the bending angles of the result in e->beta. */
static int embed_run(elsa_context *ctx, const embed_args *a, embed_inputs *e, elsa_mesh **out,
                     elsa_embed_result *r)
{
    const elsa_embed_options o = embed_options(a);
    int rc = elsa_mesh_copy(ctx, e->set->mesh[0], out);
    cli_progress prog;
    cli_progress_start(&prog, "embed", 1, a->quiet);
    if (rc)
        return rc;
    const double *Xref = embed_reference(e);
    memcpy((*out)->X, Xref, sizeof(double) * 3 * (size_t)e->t->V);
    cli_progress_note(&prog, 0, "embedding %d vertices", e->t->V);
    rc = e->in ? embed_combination(ctx, a, e->t, e->L, e->beta, Xref, &o, e->in, (*out)->X, r)
               : elsa_embed(ctx, e->t, e->L, e->beta, Xref, &o, (*out)->X, r);
    if (!rc) {
        cli_progress_step(&prog, 1);
        cli_progress_end(&prog);
    }
    if (rc == ELSA_EINPUT)
        elsa_error_prefix(ctx, "%s: ", a->lengths ? a->lengths : "the combined lengths");
    return rc;
}

/* Writes the mesh (unless --strict refuses it) and the extra outputs, prints
 * the report; returns the exit code. */
static int embed_report(elsa_context *ctx, const embed_args *a, const embed_inputs *e,
                        const elsa_mesh *out, const elsa_embed_result *r)
{
    const int failed = cli_embed_failed(r);
    int code = failed ? CLI_NUMERIC : CLI_OK;
    if (!failed || !a->strict) {
        if (elsa_mesh_write(ctx, a->output, out, NULL) ||
            (a->angles_out && cli_write_vector(ctx, a->angles_out, e->beta, e->t->E)) ||
            (a->faces && cli_faces_write(ctx, a->faces, e->t, out->X, e->L,
                                         e->in ? e->in->range : NULL, a->target.outside_margin)))
            code = cli_fail("embed", ctx);
    }
    if (!a->quiet && code != CLI_IO)
        print_report(a, e->t, r);
    fflush(stdout);
    if (failed) {
        char why[200];
        cli_embed_failure(r, why, sizeof why);
        fprintf(stderr, "elsa embed: the embedding %s%s\n", why,
                a->strict ? "; nothing written (--strict)" : "; the mesh was written anyway");
    }
    return code;
}

int elsa_cmd_embed(int argc, char **argv)
{
    embed_args a;
    memset(&a, 0, sizeof a);
    a.target = elsa_embed_target_options_default();
    a.solver = "gauss-newton";
    a.energy_tol = -1;
    a.polish = ELSA_POLISH_AUTO;
    a.ro = elsa_mesh_file_read_options_default();
    int code = parse(argc, argv, &a);
    if (code) {
        free(a.weights);
        return code < 0 ? CLI_OK : code;
    }
    elsa_context *ctx = elsa_context_alloc();
    embed_inputs e;
    memset(&e, 0, sizeof e);
    elsa_mesh *out = NULL;
    elsa_embed_result r;
    int rc = embed_inputs_read(ctx, &a, argv + optind, argc - optind, &e);
    if (!rc)
        rc = embed_run(ctx, &a, &e, &out, &r);
    code = rc ? cli_fail("embed", ctx) : embed_report(ctx, &a, &e, out, &r);
    elsa_mesh_free(&out);
    embed_inputs_free(&e);
    free(a.weights);
    elsa_context_free(&ctx);
    return code;
}
