/* elsa procrustes: Procrustes distances between the stored shapes and their
 * generalised Procrustes analysis (issue 8; lib/procrustes). */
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
    int type, reflect, gpa, store, strict, json, quiet, modes;
    const char *output, *result, *path;
    elsa_procrustes_gpa_options g;
} proc_opts;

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
    if (g->n_modes > 0 && (rc = elsa_store_result_write(ctx, st, r, "loadings", 3, dl, g->loadings)))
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

static void print_summary(const proc_opts *o, int64_t n, int32_t V, const elsa_procrustes_gpa *g,
                          double t_read, double t_dist, double t_gpa, int stored)
{
    if (o->json) {
        printf("{\n  \"store\": ");
        cli_json_string(stdout, o->path);
        printf(",\n  \"N\": %lld, \"V\": %d, \"type\": \"%s\", \"reflect\": %s,\n",
               (long long)n, V, elsa_procrustes_type_name(o->type), o->reflect ? "true" : "false");
        printf("  \"distances\": ");
        if (o->output)
            cli_json_string(stdout, o->output);
        else
            printf("null");
        printf(",\n  \"seconds\": {\"read\": %.3f, \"distances\": %.3f, \"gpa\": %.3f}", t_read,
               t_dist, t_gpa);
        if (g) {
            printf(",\n  \"gpa\": {\"result\": ");
            if (stored)
                printf("\"/results/%s\"", o->result);
            else
                printf("null");
            printf(", \"scale\": %s, \"tangent\": \"%s\", \"rmsrho\": %.17g, \"rmsd1\": %.17g, "
                   "\"objective\": %.17g, \"rotation_sweeps\": %d, \"scaling_rounds\": %d, "
                   "\"converged\": %s, \"percent\": [",
                   o->g.scale ? "true" : "false", tangent_name(o->g.tangent), g->rmsrho,
                   g->rmsd1, g->objective, g->sweeps, g->rounds,
                   g->converged ? "true" : "false");
            for (int32_t c = 0; c < g->n_pc && c < 10; c++)
                printf("%s%.17g", c ? ", " : "", g->percent[c]);
            printf("]}");
        }
        printf("\n}\n");
        return;
    }
    if (o->quiet)
        return;
    printf("%s: %lld shapes, %d landmarks\n", o->path, (long long)n, V);
    if (o->output)
        printf("distances: %s (%s%s) in %.2f s\n", !strcmp(o->output, "-") ? "stdout" : o->output,
               elsa_procrustes_type_name(o->type), o->reflect ? ", reflections" : "", t_dist);
    if (g) {
        printf("GPA (%s, %s tangent): rmsrho %.10g, rmsd1 %.10g, %d rotation sweep%s, %d "
               "scaling round%s, %.2f s%s\n",
               o->g.scale ? "scaled" : "no scaling", tangent_name(o->g.tangent), g->rmsrho,
               g->rmsd1, g->sweeps, g->sweeps == 1 ? "" : "s", g->rounds, g->rounds == 1 ? "" : "s",
               t_gpa, g->converged ? "" : ", NOT converged");
        printf("  percent variance:");
        for (int32_t c = 0; c < g->n_pc && c < 6; c++)
            printf(" %.2f", g->percent[c]);
        printf("\n");
        if (stored)
            printf("  written to %s:/results/%s\n", o->path, o->result);
    }
}

static int run(proc_opts *o)
{
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("procrustes", CLI_IO, "out of memory");
    elsa_store *st = NULL;
    elsa_procrustes_set *set = NULL;
    elsa_procrustes_gpa *g = NULL;
    double *row = NULL, *D = NULL;
    char **names = NULL;
    int64_t n = 0;
    int code = CLI_OK, stored = 0;
    double t0 = elsa_now(), t_read = 0, t_dist = 0, t_gpa = 0;
    int write_store = o->gpa && o->store;
    if (elsa_store_open(ctx, o->path, write_store ? ELSA_STORE_UPDATE : ELSA_STORE_READ, NULL,
                        &st)) {
        code = cli_fail("procrustes", ctx);
        goto done;
    }
    if (write_store)
        cli_note_stale("procrustes", st);
    n = elsa_store_N(st);
    const int32_t V = elsa_store_V(st);
    if (n < 1) {
        code = cli_error("procrustes", CLI_INPUT, "%s: the store has no shapes", o->path);
        goto done;
    }
    if (o->gpa && n < 2) {
        code = cli_error("procrustes", CLI_INPUT, "%s: a GPA needs at least 2 shapes, the store "
                                                  "has 1 (use --no-gpa for distances only)",
                         o->path);
        goto done;
    }
    names = calloc((size_t)n, sizeof *names);
    row = malloc((size_t)V * 3 * sizeof *row);
    if (!names || !row || elsa_procrustes_set_alloc(ctx, n, V, 3, &set)) {
        code = cli_error("procrustes", CLI_IO, "out of memory for %lld x %d landmarks",
                         (long long)n, V);
        goto done;
    }
    cli_progress prog;
    cli_progress_start(&prog, "procrustes", (long)n + 1, o->quiet);
    for (int64_t i = 0; i < n; i++) {
        char name[ELSA_STORE_STRING_MAX];
        if (elsa_store_row_name(ctx, st, i, name, sizeof name) ||
            elsa_store_row(ctx, st, ELSA_STORE_POSITIONS, i, row)) {
            cli_progress_end(&prog);
            code = cli_fail("procrustes", ctx);
            goto done;
        }
        names[i] = strdup(name);
        if (!names[i]) {
            code = cli_error("procrustes", CLI_IO, "out of memory");
            goto done;
        }
        if (elsa_procrustes_set_put(ctx, set, i, row)) {
            cli_progress_end(&prog);
            elsa_error_prefix(ctx, "%s: shape '%s': ", o->path, name);
            code = cli_fail("procrustes", ctx);
            goto done;
        }
        cli_progress_step(&prog, (long)i + 1);
    }
    t_read = elsa_now() - t0;
    if (o->output) {
        double t1 = elsa_now();
        cli_progress_note(&prog, (long)n, "the %lld x %lld distances", (long long)n,
                          (long long)n);
        D = malloc((size_t)n * (size_t)n * sizeof *D);
        if (!D) {
            code = cli_error("procrustes", CLI_IO, "out of memory for the %lld x %lld matrix",
                             (long long)n, (long long)n);
            goto done;
        }
        if (elsa_procrustes_distance_matrix(ctx, set, (elsa_procrustes_type)o->type, o->reflect,
                                            D)) {
            code = cli_fail("procrustes", ctx);
            goto done;
        }
        t_dist = elsa_now() - t1;
        if ((code = write_matrix(o, n, names, D)))
            goto done;
    }
    if (o->gpa) {
        double t1 = elsa_now();
        cli_progress_note(&prog, (long)n, "generalised Procrustes analysis");
        int rc = elsa_procrustes_gpa_run(ctx, set, &o->g, &g);
        t_gpa = elsa_now() - t1;
        if (rc && !g) {
            code = cli_fail("procrustes", ctx);
            goto done;
        }
        if (rc) { /* not converged: reported, written unless --strict */
            code = cli_fail("procrustes", ctx);
            if (o->strict)
                goto done;
        }
        if (write_store) {
            if (store_gpa(ctx, st, o, g) || elsa_store_commit(ctx, &st)) {
                elsa_error_prefix(ctx, "%s: ", o->path);
                code = cli_fail("procrustes", ctx);
                goto done;
            }
            stored = 1;
        }
    }
    cli_progress_step(&prog, (long)n + 1);
    cli_progress_end(&prog);
    print_summary(o, n, V, g, t_read, t_dist, t_gpa, stored);
done:
    elsa_store_close(&st); /* an uncommitted update is discarded */
    elsa_procrustes_gpa_free(&g);
    elsa_procrustes_set_free(&set);
    if (names)
        for (int64_t i = 0; i < n; i++)
            free(names[i]);
    free(names);
    free(row);
    free(D);
    elsa_context_free(&ctx);
    return code;
}

int elsa_cmd_procrustes(int argc, char **argv)
{
    enum { O_REFLECT = 256, O_NOGPA, O_NOSCALE, O_TANGENT, O_TOL, O_MODES, O_RESULT, O_NOSTORE,
           O_STRICT, O_JSON, O_MAXSWEEPS };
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
    proc_opts o = {.type = ELSA_PROCRUSTES_FULL, .gpa = 1, .store = 1, .result = "gpa"};
    o.g = elsa_procrustes_gpa_options_default();
    o.g.n_modes = 5;
    int c;
    char *end;
    optind = 1;
    while ((c = cli_getopt(argc, argv, ":t:o:qh", longopts)) != -1) {
        switch (c) {
        case 't':
            o.type = elsa_procrustes_type_parse(optarg);
            if (o.type < 0)
                return cli_usage_error("procrustes", "unknown --type '%s' (full, partial, "
                                       "riemannian, size-and-shape, rms)", optarg);
            break;
        case O_REFLECT: o.reflect = o.g.reflect = 1; break;
        case 'o': o.output = optarg; break;
        case O_NOGPA: o.gpa = 0; break;
        case O_NOSCALE: o.g.scale = 0; break;
        case O_TANGENT:
            if (!strcmp(optarg, "residual"))
                o.g.tangent = ELSA_PROCRUSTES_TANGENT_RESIDUAL;
            else if (!strcmp(optarg, "partial"))
                o.g.tangent = ELSA_PROCRUSTES_TANGENT_PARTIAL;
            else if (!strcmp(optarg, "expomap"))
                o.g.tangent = ELSA_PROCRUSTES_TANGENT_EXPOMAP;
            else
                return cli_usage_error("procrustes", "unknown --tangent '%s' (residual, partial, "
                                       "expomap)", optarg);
            break;
        case O_TOL:
            errno = 0;
            o.g.tol1 = o.g.tol2 = strtod(optarg, &end);
            if (!*optarg || *end || errno || !(o.g.tol1 >= 0) || !isfinite(o.g.tol1))
                return cli_usage_error("procrustes", "--tol wants a number >= 0, not '%s'",
                                       optarg);
            break;
        case O_MODES: {
            errno = 0;
            long v = strtol(optarg, &end, 10);
            if (!*optarg || *end || errno || v < 0 || v > 100000)
                return cli_usage_error("procrustes", "--modes wants a count >= 0, not '%s'",
                                       optarg);
            o.g.n_modes = (int32_t)v;
            break;
        }
        case O_MAXSWEEPS: {
            errno = 0;
            long v = strtol(optarg, &end, 10);
            if (!*optarg || *end || errno || v < 1 || v > 100000000)
                return cli_usage_error("procrustes", "--max-sweeps wants a count >= 1, not '%s'",
                                       optarg);
            o.g.max_sweeps = (int)v;
            break;
        }
        case O_RESULT:
            if (!*optarg || strchr(optarg, '/') || strlen(optarg) >= ELSA_STORE_STRING_MAX)
                return cli_usage_error("procrustes", "--result wants a name without '/', not "
                                       "'%s'", optarg);
            o.result = optarg;
            break;
        case O_NOSTORE: o.store = 0; break;
        case O_STRICT: o.strict = 1; break;
        case O_JSON: o.json = 1; break;
        case 'q': o.quiet = 1; break;
        case 'h': fputs(procrustes_help, stdout); return CLI_OK;
        case ':':
            return cli_usage_error("procrustes", "option '%s' needs a value", argv[optind - 1]);
        default: return cli_unknown_option("procrustes");
        }
    }
    if (argc - optind < 1)
        return cli_usage_error("procrustes", "no store given");
    if (argc - optind > 1)
        return cli_usage_error("procrustes", "one store at a time ('%s' is extra)",
                               argv[optind + 1]);
    if (!o.gpa && !o.output)
        return cli_usage_error("procrustes", "--no-gpa without -o: nothing to do");
    if (o.json && o.output && !strcmp(o.output, "-"))
        return cli_usage_error("procrustes", "--json and -o - both want stdout");
    o.path = argv[optind];
    int checked = cli_check_outputs("procrustes", &o.path, 1, &o.output, 1);
    if (checked)
        return checked;
    return run(&o);
}
