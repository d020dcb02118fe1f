/* elsa procrustes: Procrustes distances between the stored shapes and their
 * generalised Procrustes analysis (lib/procrustes). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *procrustes_help =
    "usage: elsa procrustes [options] STORE\n\n"
    "Procrustes analysis of the stored vertex positions (every vertex a landmark),\n"
    "with the definitions of Dryden & Mardia and R's shapes package.\n"
    " - Distances: -o FILE writes the N x N matrix of distances between the rows\n"
    "   as CSV: a header 'name,<name 1>,...,<name N>', then one line per row\n"
    "   starting with its name.\n"
    " - GPA (R procGPA, with scaling unless --no-scale): the mean shape, each row's\n"
    "   Riemannian distance rho to it, the PCA of the tangent coordinates; written\n"
    "   to the store under /results/<name>/ (datasets mean [V,3], rho, size,\n"
    "   scale [N], rotation [N,3,3], sdev, percent, scores [N,P], loadings\n"
    "   [K,V,3]; attributes rmsrho, rmsd1, iterations, options).\n\n"
    "options:\n"
    "  -t, --type T       distance: full (sin rho, default), partial (2 sin(rho/2)),\n"
    "                     riemannian (rho), size-and-shape, rms (size-and-shape /\n"
    "                     sqrt(V): RMS vertex distance after rigid alignment)\n"
    "      --reflect      allow reflections (distances and GPA)\n"
    "  -o, --output FILE  write the distance matrix (CSV; '-' for stdout)\n"
    "      --no-gpa       distances only (needs -o)\n"
    "      --no-scale     GPA without scaling (procGPA scale = FALSE)\n"
    "      --tangent T    residual (default), partial, expomap (procGPA tangentcoords)\n"
    "      --tol X        tol1 = tol2 of procGPA (default 1e-5)\n"
    "      --max-sweeps N cap on GPA rotation sweeps (default 10000)\n"
    "      --modes K      PCA loadings to store (default 5)\n"
    "      --result NAME  results group (default gpa)\n"
    "      --no-store     do not write the GPA into the store (print it only)\n"
    "      --strict       a GPA that did not converge is not written\n"
    "      --json         machine-readable summary on stdout\n"
    "      --progress     a line per step on stderr with the elapsed time\n"
    "                     (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet        no progress on stderr\n"
    "  -h, --help         this text\n\n"
    "exit status: 0 ok, 1 usage, 2 bad input (not a store, fewer than 2 rows for a\n"
    "GPA, a row whose vertices all coincide), 3 the GPA did not converge (written\n"
    "with its objective unless --strict), 4 I/O failure.\n";

typedef struct proc_opts {
    int type, reflect, gpa, store, strict, json, quiet, help;
    const char *output, *result, *path;
    elsa_procrustes_gpa_options g;
} proc_opts;

/* One run: what it holds open and allocated, and what it found. */
typedef struct proc_run {
    elsa_context *ctx;
    elsa_store *st;
    elsa_procrustes_set *set;
    elsa_procrustes_gpa *g; /* NULL without a GPA */
    char **names;           /* the n row names */
    double *D;              /* the n x n distances, with -o */
    int64_t n;
    int32_t V;
    int write_store, stored;
    int status; /* the exit code of a GPA kept although it did not converge */
    double t_read, t_dist, t_gpa;
    cli_progress prog; /* n + 1 steps: the rows, then the analyses */
} proc_run;

static int write_matrix(const proc_opts *o, int64_t n, char **names, const double *D)
{
    elsa_context *ctx = elsa_context_alloc();
    cli_out out;
    if (!ctx)
        return cli_error("procrustes", CLI_IO, "out of memory");
    int code = CLI_OK;
    if (cli_out_open(ctx, o->output, &out)) {
        code = cli_fail("procrustes", ctx);
        elsa_context_free(&ctx);
        return code;
    }
    cli_matrix_csv(out.f, n, names, D);
    if (cli_out_commit(ctx, &out))
        code = cli_fail("procrustes", ctx);
    cli_out_abort(&out);
    elsa_context_free(&ctx);
    return code;
}

static const char *tangent_name(elsa_procrustes_tangent t)
{
    return t == ELSA_PROCRUSTES_TANGENT_PARTIAL   ? "partial"
           : t == ELSA_PROCRUSTES_TANGENT_EXPOMAP ? "expomap"
                                                  : "residual";
}

static int store_gpa(elsa_context *ctx, elsa_store *st, const proc_opts *o,
                     const elsa_procrustes_gpa *g)
{
    const char *r = o->result;
    const int64_t n = g->n, V = g->k;
    int64_t d1[1] = {n}, dm[2] = {V, 3}, drot[3] = {n, 3, 3}, dpc[1] = {g->n_pc},
            dsc[2] = {n, g->n_pc}, dl[3] = {g->n_modes, V, 3};
    int rc;
    if ((rc = elsa_store_result_write(ctx, st, r, "mean", 2, dm, g->mean)) ||
        (rc = elsa_store_result_write(ctx, st, r, "rho", 1, d1, g->rho)) ||
        (rc = elsa_store_result_write(ctx, st, r, "size", 1, d1, g->size)) ||
        (rc = elsa_store_result_write(ctx, st, r, "scale", 1, d1, g->scale)) ||
        (rc = elsa_store_result_write(ctx, st, r, "rotation", 3, drot, g->rotation)) ||
        (rc = elsa_store_result_write(ctx, st, r, "sdev", 1, dpc, g->sdev)) ||
        (rc = elsa_store_result_write(ctx, st, r, "percent", 1, dpc, g->percent)) ||
        (rc = elsa_store_result_write(ctx, st, r, "scores", 2, dsc, g->scores)))
        return rc;
    if (g->n_modes > 0 &&
        (rc = elsa_store_result_write(ctx, st, r, "loadings", 3, dl, g->loadings)))
        return rc;
    char path[ELSA_STORE_STRING_MAX + 16];
    snprintf(path, sizeof path, "/results/%s", r);
    const struct {
        const char *key;
        double v;
    } num[] = {{"rmsrho", g->rmsrho},         {"rmsd1", g->rmsd1},
               {"objective", g->objective},   {"objective_initial", g->objective0},
               {"rotation_sweeps", g->sweeps}, {"scaling_rounds", g->rounds},
               {"converged", g->converged},   {"GSS", g->GSS},
               {"scale", o->g.scale},         {"reflect", o->g.reflect},
               {"tol1", o->g.tol1},           {"tol2", o->g.tol2}};
    for (size_t i = 0; i < sizeof num / sizeof *num; i++)
        if ((rc = elsa_store_attr_set_double(ctx, st, path, num[i].key, num[i].v)))
            return rc;
    if ((rc = elsa_store_attr_set(ctx, st, path, "kind", "procrustes-gpa")) ||
        (rc = elsa_store_attr_set(ctx, st, path, "tangent", tangent_name(o->g.tangent))) ||
        (rc = elsa_store_attr_set(ctx, st, path, "definition",
                                  "R shapes procGPA: rotation sweeps then scaling rounds until the "
                                  "objective drops by <= tol; mean = average of the fitted "
                                  "configurations; rho = riemdist(row, mean)")))
        return rc;
    return elsa_store_provenance_set(ctx, st, "command", "elsa procrustes");
}

static void print_json(const proc_opts *o, const proc_run *r)
{
    const elsa_procrustes_gpa *g = r->g;
    printf("{\n  \"store\": ");
    cli_json_string(stdout, o->path);
    printf(",\n  \"N\": %lld, \"V\": %d, \"type\": \"%s\", \"reflect\": %s,\n", (long long)r->n,
           r->V, elsa_procrustes_type_name(o->type), o->reflect ? "true" : "false");
    printf("  \"distances\": ");
    if (o->output)
        cli_json_string(stdout, o->output);
    else
        printf("null");
    printf(",\n  \"seconds\": {\"read\": %.3f, \"distances\": %.3f, \"gpa\": %.3f}", r->t_read,
           r->t_dist, r->t_gpa);
    if (g) {
        printf(",\n  \"gpa\": {\"result\": ");
        if (r->stored)
            printf("\"/results/%s\"", o->result);
        else
            printf("null");
        printf(", \"scale\": %s, \"tangent\": \"%s\", \"rmsrho\": %.17g, \"rmsd1\": %.17g, "
               "\"objective\": %.17g, \"rotation_sweeps\": %d, \"scaling_rounds\": %d, "
               "\"converged\": %s, \"percent\": [",
               o->g.scale ? "true" : "false", tangent_name(o->g.tangent), g->rmsrho, g->rmsd1,
               g->objective, g->sweeps, g->rounds, g->converged ? "true" : "false");
        for (int32_t c = 0; c < g->n_pc && c < 10; c++)
            printf("%s%.17g", c ? ", " : "", g->percent[c]);
        printf("]}");
    }
    printf("\n}\n");
}

static void print_text(const proc_opts *o, const proc_run *r)
{
    const elsa_procrustes_gpa *g = r->g;
    printf("%s: %lld shapes, %d landmarks\n", o->path, (long long)r->n, r->V);
    if (o->output)
        printf("distances: %s (%s%s) in %.2f s\n", !strcmp(o->output, "-") ? "stdout" : o->output,
               elsa_procrustes_type_name(o->type), o->reflect ? ", reflections" : "", r->t_dist);
    if (!g)
        return;
    printf("GPA (%s, %s tangent): rmsrho %.10g, rmsd1 %.10g, %d rotation sweep%s, %d "
           "scaling round%s, %.2f s%s\n",
           o->g.scale ? "scaled" : "no scaling", tangent_name(o->g.tangent), g->rmsrho, g->rmsd1,
           g->sweeps, g->sweeps == 1 ? "" : "s", g->rounds, g->rounds == 1 ? "" : "s", r->t_gpa,
           g->converged ? "" : ", NOT converged");
    printf("  percent variance:");
    for (int32_t c = 0; c < g->n_pc && c < 6; c++)
        printf(" %.2f", g->percent[c]);
    printf("\n");
    if (r->stored)
        printf("  written to %s:/results/%s\n", o->path, o->result);
}

/* Opens the store (for update when the GPA goes into it) and checks that it
 * has enough shapes for what was asked. */
static int open_store(const proc_opts *o, proc_run *r)
{
    r->write_store = o->gpa && o->store;
    if (elsa_store_open(r->ctx, o->path, r->write_store ? ELSA_STORE_UPDATE : ELSA_STORE_READ,
                        NULL, &r->st))
        return cli_fail("procrustes", r->ctx);
    if (r->write_store)
        cli_note_stale("procrustes", r->st);
    r->n = elsa_store_N(r->st);
    r->V = elsa_store_V(r->st);
    if (r->n < 1)
        return cli_error("procrustes", CLI_INPUT, "%s: the store has no shapes", o->path);
    if (o->gpa && r->n < 2)
        return cli_error("procrustes", CLI_INPUT, "%s: a GPA needs at least 2 shapes, the store "
                                                  "has 1 (use --no-gpa for distances only)",
                         o->path);
    return CLI_OK;
}

/* Row i's name into r->names and its positions (through the buffer row)
 * into the set. */
static int read_shape(const proc_opts *o, proc_run *r, int64_t i, double *row)
{
    char name[ELSA_STORE_STRING_MAX];
    if (elsa_store_row_name(r->ctx, r->st, i, name, sizeof name) ||
        elsa_store_row(r->ctx, r->st, ELSA_STORE_POSITIONS, i, row)) {
        cli_progress_end(&r->prog);
        return cli_fail("procrustes", r->ctx);
    }
    r->names[i] = strdup(name);
    if (!r->names[i])
        return cli_error("procrustes", CLI_IO, "out of memory");
    if (elsa_procrustes_set_put(r->ctx, r->set, i, row)) {
        cli_progress_end(&r->prog);
        elsa_error_prefix(r->ctx, "%s: shape '%s': ", o->path, name);
        return cli_fail("procrustes", r->ctx);
    }
    cli_progress_step(&r->prog, (long)i + 1);
    return CLI_OK;
}

/* Every row into the set; starts the progress. */
static int read_shapes(const proc_opts *o, proc_run *r)
{
    r->names = calloc((size_t)r->n, sizeof *r->names);
    double *row = malloc((size_t)r->V * 3 * sizeof *row);
    if (!r->names || !row || elsa_procrustes_set_alloc(r->ctx, r->n, r->V, 3, &r->set)) {
        free(row);
        return cli_error("procrustes", CLI_IO, "out of memory for %lld x %d landmarks",
                         (long long)r->n, r->V);
    }
    cli_progress_start(&r->prog, "procrustes", (long)r->n + 1, o->quiet);
    int code = CLI_OK;
    for (int64_t i = 0; i < r->n && !code; i++)
        code = read_shape(o, r, i, row);
    free(row);
    return code;
}

/* The distance matrix, written to -o. */
static int write_distances(const proc_opts *o, proc_run *r)
{
    const int64_t n = r->n;
    const double t1 = elsa_now();
    cli_progress_note(&r->prog, (long)n, "the %lld x %lld distances", (long long)n,
                      (long long)n);
    r->D = malloc((size_t)n * (size_t)n * sizeof *r->D);
    if (!r->D)
        return cli_error("procrustes", CLI_IO, "out of memory for the %lld x %lld matrix",
                         (long long)n, (long long)n);
    if (elsa_procrustes_distance_matrix(r->ctx, r->set, (elsa_procrustes_type)o->type,
                                        o->reflect, r->D))
        return cli_fail("procrustes", r->ctx);
    r->t_dist = elsa_now() - t1;
    return write_matrix(o, n, r->names, r->D);
}

/* The GPA, written into the store unless --no-store.  One that did not
 * converge is reported (r->status) and kept with its objective, unless
 * --strict. */
static int run_gpa(const proc_opts *o, proc_run *r)
{
    const double t1 = elsa_now();
    cli_progress_note(&r->prog, (long)r->n, "generalised Procrustes analysis");
    int rc = elsa_procrustes_gpa_run(r->ctx, r->set, &o->g, &r->g);
    r->t_gpa = elsa_now() - t1;
    if (rc && (!r->g || o->strict))
        return cli_fail("procrustes", r->ctx);
    if (rc)
        r->status = cli_fail("procrustes", r->ctx);
    if (!r->write_store)
        return CLI_OK;
    if (store_gpa(r->ctx, r->st, o, r->g) || elsa_store_commit(r->ctx, &r->st)) {
        elsa_error_prefix(r->ctx, "%s: ", o->path);
        return cli_fail("procrustes", r->ctx);
    }
    r->stored = 1;
    return CLI_OK;
}

static void proc_run_free(proc_run *r)
{
    elsa_store_close(&r->st); /* an uncommitted update is discarded */
    elsa_procrustes_gpa_free(&r->g);
    elsa_procrustes_set_free(&r->set);
    if (r->names)
        for (int64_t i = 0; i < r->n; i++)
            free(r->names[i]);
    free(r->names);
    free(r->D);
    elsa_context_free(&r->ctx);
}

static int run(const proc_opts *o)
{
    proc_run r = {.ctx = elsa_context_alloc()};
    if (!r.ctx)
        return cli_error("procrustes", CLI_IO, "out of memory");
    const double t0 = elsa_now();
    int code = open_store(o, &r);
    if (!code)
        code = read_shapes(o, &r);
    r.t_read = elsa_now() - t0;
    if (!code && o->output)
        code = write_distances(o, &r);
    if (!code && o->gpa)
        code = run_gpa(o, &r);
    if (!code) {
        cli_progress_step(&r.prog, (long)r.n + 1);
        cli_progress_end(&r.prog);
        if (o->json)
            print_json(o, &r);
        else if (!o->quiet)
            print_text(o, &r);
        code = r.status;
    }
    proc_run_free(&r);
    return code;
}

enum { O_REFLECT = 256, O_NOGPA, O_NOSCALE, O_TANGENT, O_TOL, O_MODES, O_RESULT, O_NOSTORE,
       O_STRICT, O_JSON, O_MAXSWEEPS };

/* arg as a whole number in lo..hi into *v; 0, or -1 when it is not one. */
static int parse_count(const char *arg, long lo, long hi, long *v)
{
    char *end;
    errno = 0;
    *v = strtol(arg, &end, 10);
    return !*arg || *end || errno || *v < lo || *v > hi ? -1 : 0;
}

static int parse_tangent(const char *arg, elsa_procrustes_tangent *t)
{
    if (!strcmp(arg, "residual"))
        *t = ELSA_PROCRUSTES_TANGENT_RESIDUAL;
    else if (!strcmp(arg, "partial"))
        *t = ELSA_PROCRUSTES_TANGENT_PARTIAL;
    else if (!strcmp(arg, "expomap"))
        *t = ELSA_PROCRUSTES_TANGENT_EXPOMAP;
    else
        return cli_usage_error("procrustes", "unknown --tangent '%s' (residual, partial, "
                               "expomap)", arg);
    return CLI_OK;
}

/* The option of getopt code c, with its value arg, into o. */
static int parse_option(proc_opts *o, int c, const char *arg)
{
    char *end;
    long v;
    switch (c) {
    case 't':
        o->type = elsa_procrustes_type_parse(arg);
        if (o->type < 0)
            return cli_usage_error("procrustes", "unknown --type '%s' (full, partial, "
                                   "riemannian, size-and-shape, rms)", arg);
        return CLI_OK;
    case O_REFLECT: o->reflect = o->g.reflect = 1; return CLI_OK;
    case 'o': o->output = arg; return CLI_OK;
    case O_NOGPA: o->gpa = 0; return CLI_OK;
    case O_NOSCALE: o->g.scale = 0; return CLI_OK;
    case O_TANGENT: return parse_tangent(arg, &o->g.tangent);
    case O_TOL:
        errno = 0;
        o->g.tol1 = o->g.tol2 = strtod(arg, &end);
        if (!*arg || *end || errno || !(o->g.tol1 >= 0) || !isfinite(o->g.tol1))
            return cli_usage_error("procrustes", "--tol wants a number >= 0, not '%s'", arg);
        return CLI_OK;
    case O_MODES:
        if (parse_count(arg, 0, 100000, &v))
            return cli_usage_error("procrustes", "--modes wants a count >= 0, not '%s'", arg);
        o->g.n_modes = (int32_t)v;
        return CLI_OK;
    case O_MAXSWEEPS:
        if (parse_count(arg, 1, 100000000, &v))
            return cli_usage_error("procrustes", "--max-sweeps wants a count >= 1, not '%s'",
                                   arg);
        o->g.max_sweeps = (int)v;
        return CLI_OK;
    case O_RESULT:
        if (!*arg || strchr(arg, '/') || strlen(arg) >= ELSA_STORE_STRING_MAX)
            return cli_usage_error("procrustes", "--result wants a name without '/', not '%s'",
                                   arg);
        o->result = arg;
        return CLI_OK;
    case O_NOSTORE: o->store = 0; return CLI_OK;
    case O_STRICT: o->strict = 1; return CLI_OK;
    case O_JSON: o->json = 1; return CLI_OK;
    case 'q': o->quiet = 1; return CLI_OK;
    default: return cli_unknown_option("procrustes");
    }
}

/* The command line into o: CLI_OK (o->help set for --help, where parsing
 * stops) or the usage error. */
static int parse(int argc, char **argv, proc_opts *o)
{
    static const struct option longopts[] = {
        {"type", required_argument, NULL, 't'},     {"reflect", no_argument, NULL, O_REFLECT},
        {"output", required_argument, NULL, 'o'},   {"no-gpa", no_argument, NULL, O_NOGPA},
        {"no-scale", no_argument, NULL, O_NOSCALE}, {"tangent", required_argument, NULL, O_TANGENT},
        {"tol", required_argument, NULL, O_TOL},    {"modes", required_argument, NULL, O_MODES},
        {"result", required_argument, NULL, O_RESULT},
        {"no-store", no_argument, NULL, O_NOSTORE}, {"strict", no_argument, NULL, O_STRICT},
        {"json", no_argument, NULL, O_JSON},        {"quiet", no_argument, NULL, 'q'},
        {"max-sweeps", required_argument, NULL, O_MAXSWEEPS},
        {"help", no_argument, NULL, 'h'},           {NULL, 0, NULL, 0}};
    *o = (proc_opts){.type = ELSA_PROCRUSTES_FULL, .gpa = 1, .store = 1, .result = "gpa"};
    o->g = elsa_procrustes_gpa_options_default();
    o->g.n_modes = 5;
    int c, code;
    optind = 1;
    while ((c = cli_getopt(argc, argv, ":t:o:qh", longopts)) != -1) {
        if (c == 'h') {
            o->help = 1;
            return CLI_OK;
        }
        if (c == ':')
            return cli_usage_error("procrustes", "option '%s' needs a value", argv[optind - 1]);
        if ((code = parse_option(o, c, optarg)))
            return code;
    }
    if (argc - optind < 1)
        return cli_usage_error("procrustes", "no store given");
    if (argc - optind > 1)
        return cli_usage_error("procrustes", "one store at a time ('%s' is extra)",
                               argv[optind + 1]);
    if (!o->gpa && !o->output)
        return cli_usage_error("procrustes", "--no-gpa without -o: nothing to do");
    if (o->json && o->output && !strcmp(o->output, "-"))
        return cli_usage_error("procrustes", "--json and -o - both want stdout");
    o->path = argv[optind];
    return CLI_OK;
}

int elsa_cmd_procrustes(int argc, char **argv)
{
    proc_opts o;
    int code = parse(argc, argv, &o);
    if (code || o.help) {
        if (o.help)
            fputs(procrustes_help, stdout);
        return code;
    }
    code = cli_check_outputs("procrustes", &o.path, 1, &o.output, 1);
    return code ? code : run(&o);
}
