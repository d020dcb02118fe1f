/* elsa mean, elsa pca, elsa dist: statistics of the rows of a store; and the
 * plumbing shared by the statistics commands. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmd_stats.h"

/* ---- shared plumbing ------------------------------------------------------ */

int sc_add_where(const char *cmd, sc_where *w, const char *cond, int except)
{
    const char *opt = except ? "--except" : "--where";
    if (w->n >= SC_MAX_WHERE)
        return cli_usage_error(cmd, "at most %d --where and --except conditions", SC_MAX_WHERE);
    const char *eq = strchr(cond, '=');
    if (!eq || eq == cond || !eq[1] || eq[-1] == '!')
        return cli_usage_error(cmd, "%s '%s': need KEY=VALUE (VALUE may list "
                               "alternatives: KEY=A,B)", opt, cond);
    if (strlen(cond) + 2 > sizeof w->text[0])
        return cli_usage_error(cmd, "%s '%.40s...': too long", opt, cond);
    snprintf(w->text[w->n], sizeof w->text[0], "%.*s%s%s", (int)(eq - cond), cond,
             except ? "!=" : "=", eq + 1);
    w->cond[w->n] = w->text[w->n];
    w->n++;
    return CLI_OK;
}

void sc_command_line(int argc, char **argv, char *buf, size_t size)
{
    size_t used = (size_t)snprintf(buf, size, "elsa");
    for (int i = 0; i < argc && used + 2 < size; i++) {
        int w = snprintf(buf + used, size - used, " %s", argv[i]);
        if (w < 0 || (size_t)w >= size - used)
            break;
        used += (size_t)w;
    }
}

int sc_store_results(elsa_context *ctx, const char *path, const char *cmdline, sc_writer write,
                     const void *data)
{
    elsa_store *s = NULL;
    int rc = elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &s);
    if (!rc) { /* cmdline is "elsa <cmd> ..." */
        char cmd[64];
        const char *c = strncmp(cmdline, "elsa ", 5) ? cmdline : cmdline + 5;
        snprintf(cmd, sizeof cmd, "%.*s", (int)strcspn(c, " "), c);
        cli_note_stale(cmd, s);
    }
    if (!rc)
        rc = elsa_store_provenance_set(ctx, s, "command", cmdline);
    if (!rc)
        rc = write(ctx, s, data);
    if (!rc)
        return elsa_store_commit(ctx, &s);
    elsa_store_close(&s);
    return rc;
}

const char *sc_fix_name(int fix)
{
    return fix == SC_FIX_CLAMP ? "clamp" : fix == SC_FIX_SHRINK ? "shrink" : "fail";
}

int sc_fix_lengths(elsa_context *ctx, const elsa_topology *t, const double *base,
                   const elsa_stats_examples *ex, double *L, int fix, const char *what,
                   char *note, size_t note_size)
{
    int rc = elsa_stats_fix_lengths(ctx, t, base, ex ? ex->length_min : NULL, L, fix, note,
                                    note_size);
    if (rc == ELSA_EINPUT && fix == SC_FIX_FAIL)
        return elsa_error(ctx, rc, "%s: %s (use --clamp or --shrink)", what,
                          elsa_context_message(ctx));
    return rc ? elsa_error_prefix(ctx, "%s: ", what) : ELSA_OK;
}

void sc_embedding_init(sc_embedding *em)
{
    memset(em, 0, sizeof *em);
    em->target = elsa_target_options_default();
}

int sc_embedding_option(const char *cmd, int c, const char *arg, sc_embedding *em)
{
    char *end;
    double v;
    switch (c) {
    case SC_OPT_FACES:
        em->faces = arg;
        return CLI_OK;
    case SC_OPT_MARGIN:
        v = strtod(arg, &end);
        if (end == arg || *end || !(v >= 0 && v <= 3.15))
            return cli_usage_error(cmd, "--outside-margin '%s': need radians in 0..3.15", arg);
        em->target.outside_margin = v;
        return CLI_OK;
    case SC_OPT_OUTSIDE_MAX:
        v = strtod(arg, &end);
        if (end == arg || *end || !(v >= 0 && v <= 1))
            return cli_usage_error(cmd, "--outside-max '%s': need a fraction in 0..1", arg);
        em->target.outside_max = v;
        return CLI_OK;
    default:
        return -1;
    }
}

int sc_embed_write(elsa_context *ctx, const sc_embedding *em, const elsa_topology *t,
                   const double *L, const double *beta, const double *Xref, const char *path,
                   elsa_embed_result *res)
{
    elsa_mesh *m = NULL;
    elsa_embed_target T;
    int rc = elsa_mesh_alloc(ctx, t->V, t->F, &m);
    if (!rc)
        rc = elsa_stats_examples_target(ctx, em->examples, em->store, L, beta, Xref, &T);
    if (!rc) {
        memcpy(m->faces, t->faces, sizeof(int32_t) * 3 * (size_t)t->F);
        rc = elsa_embedder_embed_target(ctx, em->emb, &T, &em->target, m->X, res);
    }
    const int write = !rc && (!cli_embed_failed(res) || !em->strict);
    if (write)
        rc = elsa_mesh_write(ctx, path, m, NULL);
    if (write && !rc && em->faces)
        rc = cli_faces_write(ctx, em->faces, t, m->X, L, T.range, em->target.outside_margin);
    elsa_mesh_free(&m);
    return rc;
}

/* ", outside 1.2% (45 edges), 3 self-intersections (examples 40)" or "". */
static void plausibility_text(const elsa_embed_result *r, char *buf, size_t size)
{
    buf[0] = '\0';
    if (r->outside < 0)
        return;
    int n = snprintf(buf, size, ", outside %.3g%% (%d edge%s)", 100 * r->outside,
                     r->outside_edges, r->outside_edges == 1 ? "" : "s");
    if (r->self_intersections >= 0 && n > 0 && (size_t)n < size)
        snprintf(buf + n, size - (size_t)n, ", %lld self-intersecting face pair%s (examples "
                 "at most %lld)", (long long)r->self_intersections,
                 r->self_intersections == 1 ? "" : "s", (long long)r->example_intersections);
}

void sc_print_quality(FILE *f, const char *label, const elsa_embed_result *r)
{
    char plaus[200];
    plausibility_text(r, plaus, sizeof plaus);
    fprintf(f, "  %s: closure energy %.3g, rms_rel %.3g, max_rel %.3g (edge %d), per-edge rms "
            "%.3g%s%s%s%s%s%s\n", label, r->closure_energy_final, r->rms_rel, r->max_rel,
            r->max_rel_edge, r->rms_rel_edge, plaus,
            r->converged ? "" : ", NOT converged (stop: ",
            r->converged ? "" : elsa_stop_reason_name(r->dihedral.stop),
            r->converged ? "" : ")",
            r->compromise ? ", elastic-shell compromise" : "",
            r->compromise ? "" : r->polish_from_reference ? ", polished from the reference mesh"
            : r->polished ? ", polished" : "");
}

void sc_json_quality(FILE *f, const elsa_embed_result *r)
{
    fprintf(f, "{\"converged\": %s, \"usable\": %s, \"stop\": \"%s\", \"closure_energy\": %.6g, "
            "\"closure_energy_final\": %.6g, \"rms_rel\": %.6g, \"max_rel\": %.6g, "
            "\"max_rel_edge\": %d, \"rms_rel_edge\": %.6g, \"outside\": %.6g, "
            "\"outside_edges\": %d, \"self_intersections\": %lld, "
            "\"example_intersections\": %lld, \"plausible\": %s, \"start\": %d, "
            "\"compromise\": %s, \"bending_weight\": %.3g, \"polished\": %s, "
            "\"polish_from_reference\": %s, \"seconds\": %.4f}",
            r->converged ? "true" : "false",
            elsa_embed_result_usable(r, NULL, 0) ? "true" : "false",
            elsa_stop_reason_name(r->dihedral.stop), r->closure_energy, r->closure_energy_final,
            r->rms_rel, r->max_rel, r->max_rel_edge, r->rms_rel_edge, r->outside,
            r->outside_edges, (long long)r->self_intersections,
            (long long)r->example_intersections, r->plausible ? "true" : "false", r->start,
            r->compromise ? "true" : "false", r->bending_weight, r->polished ? "true" : "false",
            r->polish_from_reference ? "true" : "false", r->seconds_total);
}

int sc_set_fix(const char *cmd, int *fix, int want)
{
    if (*fix != SC_FIX_FAIL && *fix != want) {
        cli_usage_error(cmd, "--clamp and --shrink exclude each other");
        return 1;
    }
    *fix = want;
    return 0;
}

int sc_parse_int(const char *text, long lo, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end || errno || v < lo || v > 1000000000L)
        return -1;
    *out = v;
    return 0;
}

/* Options every store command shares. */
typedef struct common_args {
    sc_where where;
    int quiet, json, scale_normalise, no_store, strict;
    const char *name, *output;
} common_args;

/* The store and the selection, with the command's exit code on failure. */
static int open_selection(const char *cmd, elsa_context *ctx, const char *path,
                          const common_args *a, elsa_store **s, elsa_stats_selection **sel)
{
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, s))
        return cli_fail(cmd, ctx);
    if (elsa_stats_selection_alloc(ctx, *s, a->where.n, a->where.cond, sel)) {
        int code = elsa_context_status(ctx) == ELSA_EUSAGE
                       ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                       : cli_fail(cmd, ctx);
        elsa_store_close(s);
        return code;
    }
    return CLI_OK;
}

/* ---- elsa mean --------------------------------------------------------------- */

static const char *mean_help =
    "usage: elsa mean STORE [--where KEY=VALUE]... [--except KEY=VALUE]... [-o MEAN.obj]\n"
    "                 [options]\n\n"
    "The mean shape point of the selected rows: the mean length vector and, as\n"
    "the embedder's initial guess, the circular mean of the bending angles (each\n"
    "row unwrapped to the first row's representative, so angles near +-pi\n"
    "average correctly).  Stored in the store under /results/mean[-WHERE]\n"
    "(datasets lengths, bending, rows; attributes kind, where, n, nearest_row,\n"
    "command), and with -o realised as a mesh by the embedder as a statistical\n"
    "target of the selected rows (embed/target.h: started from the rows nearest\n"
    "in length space, an elastic-shell compromise where the lengths cannot be\n"
    "met; reference: the row nearest the mean), with its quality report: the\n"
    "edge-length errors, 'outside' (the fraction of interior edges bent outside\n"
    "the rows' range of bending angles, widened by --outside-margin) and the\n"
    "self-intersecting face pairs (against the most any row has).\n\n"
    "options:\n"
    "  -w, --where KEY=VALUE  use the rows whose label KEY is VALUE (VALUE may list\n"
    "                         alternatives A,B); repeat to require several\n"
    "      --except KEY=VALUE leave out the rows whose label KEY is VALUE (or one of\n"
    "                         A,B); repeatable, combines with --where (all hold)\n"
    "  -o, --output FILE      the mean mesh (.obj, .off, .ply, .stl)\n"
    "      --name NAME        the result name (default mean or mean-WHERE)\n"
    "      --no-store         do not write the result into the store\n"
    "      --strict           do not write the mesh when it is not usable\n"
    SC_EMBEDDING_HELP
    "      --json             the summary as JSON on stdout\n"
    "      --progress         a line per step on stderr with the elapsed time\n"
    "                         (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet            no report on stdout, no progress\n"
    "  -h, --help             this text\n\n"
    "exit status: 0 ok, 1 usage, 2 bad input (not a store, unknown label or\n"
    "value, empty selection), 3 the embedding is not usable (did not converge,\n"
    "misses an edge by more than 50%, bends more than --outside-max of its\n"
    "edges outside the rows' range, or intersects itself more than any row;\n"
    "the mesh is written unless --strict), 4 I/O failure.\n";

typedef struct mean_write {
    const char *name;
    const elsa_stats_mean *m;
    const elsa_stats_selection *sel;
} mean_write;

static int write_mean(elsa_context *ctx, elsa_store *s, const void *data)
{
    const mean_write *w = data;
    const int64_t E = w->m->E, n = w->sel->n;
    double *rows = elsa_malloc(ctx, (size_t)n, sizeof *rows);
    if (!rows)
        return ELSA_ENOMEM;
    for (int64_t i = 0; i < n; i++)
        rows[i] = (double)w->sel->rows[i];
    int64_t d1[1] = {E}, dn[1] = {n};
    int rc = elsa_store_result_write(ctx, s, w->name, "lengths", 1, d1, w->m->lengths);
    if (!rc)
        rc = elsa_store_result_write(ctx, s, w->name, "bending", 1, d1, w->m->bending);
    if (!rc)
        rc = elsa_store_result_write(ctx, s, w->name, "rows", 1, dn, rows);
    elsa_free(rows);
    char path[ELSA_STORE_STRING_MAX + 16];
    snprintf(path, sizeof path, "/results/%s", w->name);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "kind", "mean");
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "where", w->sel->where);
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "n", (double)n);
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "nearest_row", (double)w->m->nearest_row);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "bending_mean", "circular (unwrapped to the "
                                 "first row)");
    return rc;
}

static int parse_common(const char *cmd, int c, common_args *a)
{
    switch (c) {
    case 'w': return sc_add_where(cmd, &a->where, optarg, 0);
    case SC_OPT_EXCEPT: return sc_add_where(cmd, &a->where, optarg, 1);
    case 'o': a->output = optarg; return CLI_OK;
    case 'N': a->name = optarg; return CLI_OK;
    case 'n': a->no_store = 1; return CLI_OK;
    case 'x': a->strict = 1; return CLI_OK;
    case 'j': a->json = 1; return CLI_OK;
    case 'q': a->quiet = 1; return CLI_OK;
    case 's': a->scale_normalise = 1; return CLI_OK;
    default: return cli_unknown_option(cmd);
    }
}

#define COMMON_LONGOPTS                                                                      \
    {"where", required_argument, NULL, 'w'}, {"except", required_argument, NULL, SC_OPT_EXCEPT}, \
        {"output", required_argument, NULL, 'o'}, {"name", required_argument, NULL, 'N'}, {"no-store", no_argument, NULL, 'n'},        \
        {"strict", no_argument, NULL, 'x'}, {"json", no_argument, NULL, 'j'},                \
        {"quiet", no_argument, NULL, 'q'}, {"help", no_argument, NULL, 'h'}

int elsa_cmd_mean(int argc, char **argv)
{
    const char *cmd = "mean";
    static const struct option longopts[] = {COMMON_LONGOPTS, SC_EMBEDDING_LONGOPTS,
                                             {NULL, 0, NULL, 0}};
    common_args a;
    memset(&a, 0, sizeof a);
    sc_embedding em;
    sc_embedding_init(&em);
    int c;
    char cmdline[4096]; /* before getopt_long permutes argv */
    sc_command_line(argc, argv, cmdline, sizeof cmdline);
    optind = 1;
    while ((c = cli_getopt(argc, argv, "w:o:qh", longopts)) != -1) {
        if (c == 'h') {
            fputs(mean_help, stdout);
            return CLI_OK;
        }
        int code = sc_embedding_option(cmd, c, optarg, &em);
        if (code < 0)
            code = parse_common(cmd, c, &a);
        if (code)
            return code;
    }
    if (em.faces && !a.output)
        return cli_usage_error(cmd, "--report-faces needs -o (the mesh it describes)");
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    if (a.output && !elsa_mesh_file_supported(a.output))
        return cli_usage_error(cmd, "-o '%s': unknown mesh format (use .obj, .off, .ply or .stl)",
                               a.output);
    const char *path = argv[optind];
    const char *outs[2] = {a.output, em.faces};
    int checked = cli_check_outputs(cmd, &path, 1, outs, 2);
    if (checked)
        return checked;
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    elsa_stats_selection *sel = NULL;
    elsa_stats_mean *m = NULL;
    elsa_stats_examples *ex = NULL;
    elsa_mesh *ref = NULL;
    double *beta = NULL;
    elsa_embed_result r;
    memset(&r, 0, sizeof r);
    char name[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
    int code = open_selection(cmd, ctx, path, &a, &s, &sel);
    if (code)
        goto done;
    if (a.name)
        snprintf(name, sizeof name, "%s", a.name);
    else
        elsa_stats_result_name("mean", sel, name, sizeof name);
    if (strlen(name) >= ELSA_STORE_STRING_MAX || strchr(name, '/') || !name[0]) {
        code = cli_usage_error(cmd, "result name '%s': 1 to 255 bytes without '/'", name);
        goto done;
    }
    cli_progress prog;
    cli_progress_start(&prog, cmd, a.output ? 2 : 1, a.quiet);
    cli_progress_note(&prog, 0, "mean of %lld row%s", (long long)sel->n, sel->n == 1 ? "" : "s");
    if (elsa_stats_mean_run(ctx, s, sel, NULL, &m)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    char row_name[ELSA_STORE_STRING_MAX] = ""; /* of the nearest row, for the report */
    if (elsa_store_row_name(ctx, s, m->nearest_row, row_name, sizeof row_name)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    const elsa_topology *t = elsa_store_topology(s);
    if (a.output) {
        cli_progress_note(&prog, 1, "embedding %s", a.output);
        beta = malloc(sizeof(double) * (size_t)t->E);
        if (!beta) {
            code = cli_error(cmd, CLI_IO, "out of memory");
            goto done;
        }
        memcpy(beta, m->bending, sizeof(double) * (size_t)t->E);
        char note[800];
        em.strict = a.strict;
        em.store = s;
        if (sc_fix_lengths(ctx, t, NULL, NULL, m->lengths, SC_FIX_FAIL, "the mean", note,
                           sizeof note) ||
            elsa_store_row_mesh(ctx, s, m->nearest_row, &ref) ||
            elsa_stats_examples_alloc(ctx, s, sel, 0, 1, &ex) ||
            elsa_embedder_alloc(ctx, t, NULL, &em.emb)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        em.examples = ex;
        if (sc_embed_write(ctx, &em, t, m->lengths, beta, ref->X, a.output, &r)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    elsa_store_close(&s);
    cli_progress_step(&prog, prog.total);
    cli_progress_end(&prog);
    if (!a.no_store) {
        mean_write w = {name, m, sel};
        if (sc_store_results(ctx, path, cmdline, write_mean, &w)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    code = a.output && cli_embed_failed(&r) ? CLI_NUMERIC : CLI_OK;
    if (a.json && !a.quiet) {
        printf("{\"store\": ");
        cli_json_string(stdout, path);
        printf(", \"where\": ");
        cli_json_string(stdout, sel->where);
        printf(", \"rows\": %lld, \"E\": %d, \"result\": ", (long long)m->n, m->E);
        cli_json_string(stdout, a.no_store ? "" : name);
        printf(", \"nearest_row\": %lld, \"nearest_name\": ", (long long)m->nearest_row);
        cli_json_string(stdout, row_name);
        printf(", \"nearest_distance\": %.9g, \"seconds\": %.4f", m->nearest_distance,
               m->seconds);
        if (a.output) {
            printf(", \"output\": ");
            cli_json_string(stdout, a.output);
            printf(", \"quality\": ");
            sc_json_quality(stdout, &r);
        }
        printf("}\n");
    } else if (!a.quiet) {
        printf("mean of %lld row%s%s%s%s of %s (E %d) in %.2fs\n", (long long)m->n,
               m->n == 1 ? "" : "s",
               sel->where[0] ? " (" : "", sel->where, sel->where[0] ? ")" : "", path, m->E,
               m->seconds);
        if (!a.no_store)
            printf("  stored: /results/%s (lengths, bending, rows)\n", name);
        printf("  nearest row: %s (row %lld) at distance %.6g\n", row_name,
               (long long)m->nearest_row, m->nearest_distance);
        if (a.output && (!cli_embed_failed(&r) || !a.strict))
            printf("  written: %s\n", a.output);
        if (a.output)
            sc_print_quality(stdout, "embedded", &r);
    }
    if (a.output && cli_embed_failed(&r)) {
        char why[200];
        cli_embed_failure(&r, why, sizeof why);
        fprintf(stderr, "elsa mean: the embedding %s%s\n", why,
                a.strict ? "; nothing written (--strict)" : "");
    }
done:
    elsa_embedder_free(&em.emb);
    elsa_stats_examples_free(&ex);
    elsa_mesh_free(&ref);
    free(beta);
    elsa_stats_mean_free(&m);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return code;
}

/* ---- elsa pca -------------------------------------------------------------------- */

static const char *pca_help =
    "usage: elsa pca STORE [--modes K] [--where KEY=VALUE]... [--except KEY=VALUE]...\n"
    "                [--scale-normalise]\n\n"
    "Principal component analysis of the selected rows' length vectors: the mean,\n"
    "orthonormal modes in edge space (sign: the largest-magnitude entry\n"
    "positive), variances (n - 1 denominator), explained and cumulative\n"
    "fractions, and the scores of every row; plus the least-squares regression of\n"
    "the bending angles on the scores (beta ~ beta_mean + B s, the initial guess\n"
    "of 'elsa walk').  Uses the n x n Gram matrix (BLAS dsyrk over column stripes\n"
    "of the rows, read once from the store; LAPACK dsyevr) when n < E, the E x E\n"
    "covariance otherwise.  Stored under /results/pca[-WHERE]: mean, modes [k,E],\n"
    "variances, explained, cumulative, scores [n,k], rows, scale, row_norms2,\n"
    "gram [n,n], bending_mean, bending_modes [E,k]; attributes kind, modes, n, E,\n"
    "method, scale_normalise, where, total_variance.\n\n"
    "options:\n"
    "  -k, --modes K          modes to keep (default: all of non-zero variance,\n"
    "                         at most min(n - 1, E))\n"
    "  -w, --where KEY=VALUE  select rows by label (repeatable)\n"
    "      --except KEY=VALUE leave out the rows whose label KEY is VALUE (or one of\n"
    "                         A,B); repeatable, combines with --where (all hold)\n"
    "  -s, --scale-normalise  divide every row by its sum first (the paper's Eq. 12)\n"
    "      --method M         auto (default), gram or covariance\n"
    "      --name NAME        the result name (default pca or pca-WHERE)\n"
    "      --no-store         compute and report only\n"
    "      --json             the summary as JSON on stdout\n"
    "      --progress         a line per step on stderr with the elapsed time\n"
    "                         (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet            no report on stdout, no progress\n"
    "  -h, --help             this text\n\n"
    "exit status: 0 ok, 1 usage (K > min(n - 1, E)), 2 bad input (not a store,\n"
    "unknown label or value, empty selection, fewer than 2 rows, a mode of zero\n"
    "variance asked for), 3 the eigensolver failed, 4 I/O failure.\n";

typedef struct pca_write {
    const char *name;
    const elsa_stats_pca *p;
} pca_write;

static int write_pca(elsa_context *ctx, elsa_store *s, const void *data)
{
    const pca_write *w = data;
    return elsa_stats_pca_write(ctx, s, w->name, w->p);
}

int elsa_cmd_pca(int argc, char **argv)
{
    const char *cmd = "pca";
    static const struct option longopts[] = {
        COMMON_LONGOPTS, {"modes", required_argument, NULL, 'k'},
        {"scale-normalise", no_argument, NULL, 's'}, {"scale-normalize", no_argument, NULL, 's'},
        {"method", required_argument, NULL, 'M'}, {NULL, 0, NULL, 0}};
    common_args a;
    memset(&a, 0, sizeof a);
    elsa_stats_pca_options o = elsa_stats_pca_options_default();
    int c;
    long v;
    char cmdline[4096]; /* before getopt_long permutes argv */
    sc_command_line(argc, argv, cmdline, sizeof cmdline);
    optind = 1;
    while ((c = cli_getopt(argc, argv, "w:k:sqh", longopts)) != -1) {
        if (c == 'h') {
            fputs(pca_help, stdout);
            return CLI_OK;
        }
        if (c == 'k') {
            if (sc_parse_int(optarg, 1, &v))
                return cli_usage_error(cmd, "--modes '%s': need a whole number "
                                       "in 1..1000000000", optarg);
            o.modes = (int32_t)v;
            continue;
        }
        if (c == 'M') {
            if (!strcmp(optarg, "auto"))
                o.method = ELSA_STATS_PCA_AUTO;
            else if (!strcmp(optarg, "gram"))
                o.method = ELSA_STATS_PCA_GRAM;
            else if (!strcmp(optarg, "covariance"))
                o.method = ELSA_STATS_PCA_COVARIANCE;
            else
                return cli_usage_error(cmd, "--method '%s': auto, gram or covariance", optarg);
            continue;
        }
        if (c == 'o')
            return cli_usage_error(cmd, "pca writes into the store; use 'elsa project' or "
                                   "'elsa export' for files");
        if (c == 'x')
            return cli_usage_error(cmd, "--strict: pca embeds no mesh");
        int code = parse_common(cmd, c, &a);
        if (code)
            return code;
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    o.data.scale_normalise = a.scale_normalise;
    const char *path = argv[optind];
    { /* pca writes no file but the store itself (copy-on-write) */
        int checked = cli_check_outputs(cmd, &path, 1, NULL, 0);
        if (checked)
            return checked;
    }
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    elsa_stats_selection *sel = NULL;
    elsa_stats_pca *p = NULL;
    char name[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
    int code = open_selection(cmd, ctx, path, &a, &s, &sel);
    if (code)
        goto done;
    if (a.name)
        snprintf(name, sizeof name, "%s", a.name);
    else
        elsa_stats_result_name(a.scale_normalise ? "pca-scaled" : "pca", sel, name, sizeof name);
    if (strlen(name) >= ELSA_STORE_STRING_MAX || strchr(name, '/') || !name[0]) {
        code = cli_usage_error(cmd, "result name '%s': 1 to 255 bytes without '/'", name);
        goto done;
    }
    {
        /* the E x E covariance is rarely what one wants on meshes: say what it costs */
        const double E = elsa_store_topology(s)->E, gib = E * E * 8 / 1073741824.0;
        if (o.method == ELSA_STATS_PCA_COVARIANCE && gib > 1 && !a.quiet)
            fprintf(stderr, "elsa pca: warning: --method covariance builds the %.0f x %.0f "
                    "covariance (%.1f GiB, O(E^3) to decompose); gram needs %lld x %lld\n", E,
                    E, gib, (long long)sel->n, (long long)sel->n);
    }
    cli_progress prog;
    cli_progress_start(&prog, cmd, a.no_store ? 1 : 2, a.quiet);
    cli_progress_note(&prog, 0, "PCA of %lld rows", (long long)sel->n);
    if (elsa_stats_pca_run(ctx, s, sel, &o, &p)) {
        code = elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                   : cli_fail(cmd, ctx);
        goto done;
    }
    elsa_store_close(&s);
    double t = elsa_now();
    if (!a.no_store)
        cli_progress_note(&prog, 1, "storing /results/%s", name);
    if (!a.no_store) {
        pca_write w = {name, p};
        if (sc_store_results(ctx, path, cmdline, write_pca, &w)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    double t_store = elsa_now() - t;
    cli_progress_step(&prog, prog.total);
    cli_progress_end(&prog);
    const char *method = p->method == ELSA_STATS_PCA_GRAM ? "gram" : "covariance";
    if (a.json && !a.quiet) {
        printf("{\"store\": ");
        cli_json_string(stdout, path);
        printf(", \"where\": ");
        cli_json_string(stdout, sel->where);
        printf(", \"result\": ");
        cli_json_string(stdout, a.no_store ? "" : name);
        printf(", \"rows\": %lld, \"E\": %d, \"modes\": %d, \"method\": \"%s\", "
               "\"scale_normalise\": %s, \"total_variance\": %.12g,\n  \"variances\": [",
               (long long)p->n, p->E, p->k, method, p->scale_normalise ? "true" : "false",
               p->total_variance);
        for (int32_t j = 0; j < p->k; j++)
            printf("%s%.12g", j ? ", " : "", p->variances[j]);
        printf("],\n  \"explained\": [");
        for (int32_t j = 0; j < p->k; j++)
            printf("%s%.9g", j ? ", " : "", p->explained[j]);
        printf("],\n  \"cumulative\": [");
        for (int32_t j = 0; j < p->k; j++)
            printf("%s%.9g", j ? ", " : "", p->cumulative[j]);
        printf("],\n  \"seconds\": {\"read\": %.4f, \"gram\": %.4f, \"eigen\": %.4f, "
               "\"modes\": %.4f, \"bending\": %.4f, \"store\": %.4f, \"total\": %.4f}, "
               "\"gram_gflops\": %.3f}\n", p->seconds_read, p->seconds_gram, p->seconds_eigen,
               p->seconds_modes, p->seconds_bending, t_store, p->seconds_total + t_store,
               p->seconds_gram > 0 ? p->gram_flops / p->seconds_gram * 1e-9 : 0);
    } else if (!a.quiet) {
        printf("PCA of %lld rows%s%s%s x %d edges (%s%s): %d mode%s, total variance %.6g\n",
               (long long)p->n, sel->where[0] ? " (" : "", sel->where, sel->where[0] ? ")" : "",
               p->E, method, p->scale_normalise ? ", scale-normalised" : "", p->k, p->k == 1 ? "" : "s",
               p->total_variance);
        printf("  mode   variance       sd             explained  cumulative\n");
        for (int32_t j = 0; j < p->k && j < 12; j++)
            printf("  %4d   %-13.6g  %-13.6g  %7.3f%%  %8.3f%%\n", j + 1, p->variances[j],
                   sqrt(p->variances[j]), 100 * p->explained[j], 100 * p->cumulative[j]);
        if (p->k > 12)
            printf("  ... (%d modes in all; --json lists them)\n", p->k);
        printf("  time: read %.3fs, gram %.3fs (%.2f GFLOP/s), eigen %.3fs, modes %.3fs, "
               "bending %.3fs, store %.3fs\n", p->seconds_read, p->seconds_gram,
               p->seconds_gram > 0 ? p->gram_flops / p->seconds_gram * 1e-9 : 0,
               p->seconds_eigen, p->seconds_modes, p->seconds_bending, t_store);
        if (!a.no_store)
            printf("  stored: /results/%s\n", name);
    }
done:
    elsa_stats_pca_free(&p);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return code;
}

/* ---- elsa dist ---------------------------------------------------------------------- */

static const char *dist_help =
    "usage: elsa dist STORE [--where KEY=VALUE]... [--scale-normalise] -o DIST.csv\n"
    "                 [--nearest K [--nearest-output FILE.csv]] [--by LABEL]...\n\n"
    "The n x n matrix of Euclidean distances between the selected rows' length\n"
    "vectors, by the Gram trick: D_ij^2 = G_ii + G_jj - 2 G_ij with G the\n"
    "centred Gram matrix (rows read once, dsyrk over column stripes); nearly equal\n"
    "rows are recomputed directly, so identical shapes are exactly 0 apart.\n"
    "--scale-normalise divides every length vector by its sum first (the paper's\n"
    "Eq. 12), so shapes that differ only in size are 0 apart.\n\n"
    "options:\n"
    "  -o, --output FILE      the matrix as CSV: header name,<row names>; one line\n"
    "                         per row (\"-\" for stdout)\n"
    "  -w, --where KEY=VALUE  select rows by label (repeatable)\n"
    "      --except KEY=VALUE leave out the rows whose label KEY is VALUE (or one of\n"
    "                         A,B); repeatable, combines with --where (all hold)\n"
    "  -s, --scale-normalise  scale every row to sum 1 first\n"
    "      --nearest K        the K nearest rows of every row: CSV name,rank,\n"
    "                         neighbour,distance (to stdout unless --nearest-output)\n"
    "      --nearest-output FILE  where to write it\n"
    "      --store            also store the matrix as /results/dist[-WHERE]/distances\n"
    "      --name NAME        with --store: the result name (dist[-scaled][-WHERE])\n"
    SC_BY_HELP
    "      --json             a summary as JSON on stdout (with --by: \"retrieval\")\n"
    "      --progress         a line per step on stderr with the elapsed time\n"
    "                         (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet            no summary, no progress\n"
    "  -h, --help             this text\n\n"
    "The summary and the --by table are not printed when a CSV goes to stdout.\n\n"
    "exit status: 0 ok, 1 usage, 2 bad input (not a store, unknown label, empty\n"
    "selection, a --by label whose values are all distinct), 4 I/O failure.\n";

typedef struct dist_write {
    const char *name;
    int64_t n;
    const double *D;
    const elsa_stats_selection *sel;
    int scale_normalise;
} dist_write;

static int write_dist(elsa_context *ctx, elsa_store *s, const void *data)
{
    const dist_write *w = data;
    int64_t dims[2] = {w->n, w->n};
    if (strlen(w->name) >= ELSA_STORE_STRING_MAX || strchr(w->name, '/'))
        return elsa_error(ctx, ELSA_EUSAGE, "result name '%s': 1 to 255 bytes without '/'",
                          w->name);
    int rc = elsa_store_result_write(ctx, s, w->name, "distances", 2, dims, w->D);
    double *rows = elsa_malloc(ctx, (size_t)w->n, sizeof *rows);
    if (!rc && !rows)
        rc = ELSA_ENOMEM;
    for (int64_t i = 0; i < w->n && !rc; i++)
        rows[i] = (double)w->sel->rows[i];
    if (!rc)
        rc = elsa_store_result_write(ctx, s, w->name, "rows", 1, dims, rows);
    elsa_free(rows);
    char path[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX + 16];
    snprintf(path, sizeof path, "/results/%s", w->name);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "kind", "dist");
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "where", w->sel->where);
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "scale_normalise", w->scale_normalise);
    return rc;
}

int elsa_cmd_dist(int argc, char **argv)
{
    const char *cmd = "dist";
    static const struct option longopts[] = {
        COMMON_LONGOPTS, {"scale-normalise", no_argument, NULL, 's'},
        {"scale-normalize", no_argument, NULL, 's'}, {"nearest", required_argument, NULL, 'K'},
        {"nearest-output", required_argument, NULL, 'O'}, {"store", no_argument, NULL, 'S'},
        SC_BY_LONGOPTS, {NULL, 0, NULL, 0}};
    common_args a;
    memset(&a, 0, sizeof a);
    sc_by by = {0};
    sc_retrieval ret = {0};
    long nearest = 0;
    int store = 0;
    const char *nearest_out = NULL;
    int c;
    char cmdline[4096]; /* before getopt_long permutes argv */
    sc_command_line(argc, argv, cmdline, sizeof cmdline);
    optind = 1;
    while ((c = cli_getopt(argc, argv, "w:o:sqh", longopts)) != -1) {
        if (c == 'h') {
            fputs(dist_help, stdout);
            return CLI_OK;
        }
        if (c == 'K') {
            if (sc_parse_int(optarg, 1, &nearest))
                return cli_usage_error(cmd, "--nearest '%s': need a whole number "
                                       "in 1..1000000000", optarg);
            continue;
        }
        if (c == 'O') {
            nearest_out = optarg;
            continue;
        }
        if (c == 'S') {
            store = 1;
            continue;
        }
        int byc = sc_by_option(cmd, c, optarg, &by);
        if (byc >= 0) {
            if (byc)
                return byc;
            continue;
        }
        if (c == 'x')
            return cli_usage_error(cmd, "--strict: dist embeds no mesh");
        if (c == 'n')
            return cli_usage_error(cmd, "--no-store: dist stores nothing unless --store");
        int code = parse_common(cmd, c, &a);
        if (code)
            return code;
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    if (!a.output && !nearest && !store && !by.n)
        return cli_usage_error(cmd, "no output given (-o DIST.csv, --nearest K, --store or "
                               "--by LABEL)");
    if (nearest_out && !nearest)
        return cli_usage_error(cmd, "--nearest-output needs --nearest K");
    if (sc_by_check(cmd, &by))
        return CLI_USAGE;
    const char *path = argv[optind];
    const char *outs[3] = {a.output, nearest_out, by.output};
    int checked = cli_check_outputs(cmd, &path, 1, outs, 3);
    if (checked)
        return checked;
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    elsa_stats_selection *sel = NULL;
    elsa_stats_data *d = NULL;
    double *D = NULL, *nd = NULL;
    int64_t *ni = NULL;
    char **names = NULL;
    int64_t n = 0, refined = 0;
    cli_out out = {0}, nout = {0};
    char name[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
    double t0 = elsa_now();
    int code = open_selection(cmd, ctx, path, &a, &s, &sel);
    if (code)
        goto done;
    n = sel->n;
    if (nearest && nearest > n - 1) {
        code = cli_usage_error(cmd, "--nearest %ld: the selection has %lld row%s (at most %lld "
                               "neighbour%s)", nearest, (long long)n, n == 1 ? "" : "s",
                               (long long)(n - 1), n - 1 == 1 ? "" : "s");
        goto done;
    }
    if (by.n && (code = sc_retrieval_labels(cmd, ctx, s, sel, &by, &ret)))
        goto done;
    elsa_stats_data_options dopt = elsa_stats_data_options_default();
    dopt.scale_normalise = a.scale_normalise;
    D = malloc(sizeof(double) * (size_t)(n * n));
    names = calloc((size_t)n, sizeof *names);
    if (!D || !names) {
        code = cli_error(cmd, CLI_IO, "out of memory");
        goto done;
    }
    for (int64_t i = 0; i < n; i++) {
        names[i] = malloc(ELSA_STORE_STRING_MAX);
        if (!names[i] || elsa_store_row_name(ctx, s, sel->rows[i], names[i], ELSA_STORE_STRING_MAX)) {
            code = names[i] ? cli_fail(cmd, ctx) : cli_error(cmd, CLI_IO, "out of memory");
            goto done;
        }
    }
    cli_progress prog;
    cli_progress_start(&prog, cmd, 2, a.quiet);
    cli_progress_note(&prog, 0, "distances of %lld rows", (long long)n);
    if (elsa_stats_data_load(ctx, s, sel, &dopt, &d) ||
        elsa_stats_distance_matrix(ctx, d, NULL, D, &refined)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    elsa_store_close(&s);
    cli_progress_note(&prog, 1, "writing");
    if (by.n) {
        const double *mats[1] = {D};
        const char *ids[1] = {"edge"};
        const char *labels[1] = {a.scale_normalise ? "edge lengths (scale-normalised)"
                                                  : "edge lengths"};
        if ((code = sc_retrieval_score(cmd, ctx, &ret, 1, mats, ids, labels)))
            goto done;
    }
    if (a.output) {
        if (cli_out_open(ctx, a.output, &out)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        cli_matrix_csv(out.f, n, names, D);
        if (cli_out_commit(ctx, &out)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    if (nearest) {
        ni = malloc(sizeof(int64_t) * (size_t)(n * nearest));
        nd = malloc(sizeof(double) * (size_t)(n * nearest));
        if (!ni || !nd) {
            code = cli_error(cmd, CLI_IO, "out of memory");
            goto done;
        }
        elsa_stats_nearest(ctx, n, D, (int32_t)nearest, ni, nd);
        if (cli_out_open(ctx, nearest_out ? nearest_out : "-", &nout)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        fputs("name,rank,neighbour,distance\n", nout.f);
        for (int64_t i = 0; i < n; i++)
            for (long k = 0; k < nearest; k++) {
                cli_csv_field(nout.f, names[i]);
                fprintf(nout.f, ",%ld,", k + 1);
                cli_csv_field(nout.f, names[ni[i * nearest + k]]);
                fprintf(nout.f, ",%.17g\n", nd[i * nearest + k]);
            }
        if (cli_out_commit(ctx, &nout)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    if (by.output && sc_retrieval_csv(ctx, by.output, &ret)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    if (store) {
        elsa_stats_result_name(a.scale_normalise ? "dist-scaled" : "dist", sel, name,
                               sizeof name);
        if (a.name)
            snprintf(name, sizeof name, "%s", a.name);
        dist_write w = {name, n, D, sel, a.scale_normalise};
        if (sc_store_results(ctx, path, cmdline, write_dist, &w)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    cli_progress_step(&prog, 2);
    cli_progress_end(&prog);
    double mx = 0;
    for (int64_t i = 0; i < n * n; i++)
        mx = D[i] > mx ? D[i] : mx;
    int to_stdout = (a.output && !strcmp(a.output, "-")) || (nearest && !nearest_out);
    if (!a.quiet && !to_stdout) {
        if (a.json) {
            printf("{\"rows\": %lld, \"scale_normalise\": %s, \"max_distance\": %.12g, "
                   "\"refined_pairs\": %lld, \"seconds\": %.4f", (long long)n,
                   a.scale_normalise ? "true" : "false", mx, (long long)refined,
                   elsa_now() - t0);
            if (by.n) {
                printf(", \"retrieval\": ");
                sc_retrieval_json(stdout, &ret);
            }
            printf("}\n");
        } else {
            printf("distances of %lld rows%s%s%s%s: max %.6g, %lld near-equal pairs recomputed "
                   "directly, %.2fs%s%s\n", (long long)n, sel->where[0] ? " (" : "", sel->where,
                   sel->where[0] ? ")" : "", a.scale_normalise ? ", scale-normalised" : "", mx,
                   (long long)refined, elsa_now() - t0, a.output ? " -> " : "",
                   a.output ? a.output : "");
            if (by.n)
                sc_retrieval_print(stdout, &ret);
        }
    }
done:
    sc_retrieval_free(&ret);
    cli_out_abort(&out);
    cli_out_abort(&nout);
    if (names)
        for (int64_t i = 0; i < n; i++)
            free(names[i]);
    free(names);
    free(D);
    free(ni);
    free(nd);
    elsa_stats_data_free(&d);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return code;
}
