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
    em->target = elsa_embed_target_options_default();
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

int sc_embedding_open(elsa_context *ctx, sc_embedding *em, const elsa_store *s,
                      const elsa_stats_selection *rows, int strict)
{
    em->store = s;
    em->strict = strict;
    return elsa_stats_examples_alloc(ctx, s, rows, 0, 1, &em->examples);
}

void sc_embedding_close(sc_embedding *em)
{
    elsa_embed_plan_free(&em->emb);
    elsa_stats_examples_free(&em->examples);
}

int sc_embed_write(elsa_context *ctx, sc_embedding *em, const elsa_topology *t, const double *L,
                   const double *beta, const double *Xref, const char *path,
                   elsa_embed_result *res)
{
    if (!em->emb && elsa_embed_plan_alloc(ctx, t, NULL, &em->emb))
        return elsa_context_status(ctx);
    elsa_mesh *m = NULL;
    elsa_embed_target T;
    int rc = elsa_mesh_alloc(ctx, t->V, t->F, &m);
    if (!rc)
        rc = elsa_stats_examples_target(ctx, em->examples, em->store, L, beta, Xref, &T);
    if (!rc) {
        memcpy(m->faces, t->faces, sizeof(int32_t) * 3 * (size_t)t->F);
        rc = elsa_embed_plan_embed_target(ctx, em->emb, &T, &em->target, m->X, res);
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
    fprintf(f,
            "  %s: closure energy %.3g, rms_rel %.3g, max_rel %.3g (edge %d), per-edge rms "
            "%.3g%s%s%s%s%s%s\n",
            label, r->closure_energy_final, r->rms_rel, r->max_rel, r->max_rel_edge,
            r->rms_rel_edge, plaus, r->converged ? "" : ", NOT converged (stop: ",
            r->converged ? "" : elsa_embed_stop_reason_name(r->dihedral.stop),
            r->converged ? "" : ")", r->compromise ? ", elastic-shell compromise" : "",
            r->compromise              ? ""
            : r->polish_from_reference ? ", polished from the reference mesh"
            : r->polished              ? ", polished"
                                       : "");
}

void sc_json_quality(FILE *f, const elsa_embed_result *r)
{
    fprintf(f,
            "{\"converged\": %s, \"usable\": %s, \"stop\": \"%s\", \"closure_energy\": %.6g, "
            "\"closure_energy_final\": %.6g, \"rms_rel\": %.6g, \"max_rel\": %.6g, "
            "\"max_rel_edge\": %d, \"rms_rel_edge\": %.6g, \"outside\": %.6g, "
            "\"outside_edges\": %d, \"self_intersections\": %lld, "
            "\"example_intersections\": %lld, \"plausible\": %s, \"start\": %d, "
            "\"compromise\": %s, \"bending_weight\": %.3g, \"polished\": %s, "
            "\"polish_from_reference\": %s, \"seconds\": %.4f}",
            r->converged ? "true" : "false",
            elsa_embed_result_usable(r, NULL, 0) ? "true" : "false",
            elsa_embed_stop_reason_name(r->dihedral.stop), r->closure_energy,
            r->closure_energy_final, r->rms_rel, r->max_rel, r->max_rel_edge, r->rms_rel_edge,
            r->outside, r->outside_edges, (long long)r->self_intersections,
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

int sc_fail(const char *cmd, const elsa_context *ctx)
{
    return elsa_context_status(ctx) == ELSA_EUSAGE
               ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
               : cli_fail(cmd, ctx);
}

int sc_embed_verdict(const char *cmd, const elsa_embed_result *r, int strict)
{
    if (!cli_embed_failed(r))
        return CLI_OK;
    char why[200];
    cli_embed_failure(r, why, sizeof why);
    fprintf(stderr, "elsa %s: the embedding %s%s\n", cmd, why,
            strict ? "; nothing written (--strict)" : "");
    return CLI_NUMERIC;
}

/* Options every store command shares. */
typedef struct common_args {
    sc_where where;
    int quiet, json, scale_normalise, no_store, strict;
    const char *name, *output;
    const char *path;   /* the store */
    char cmdline[4096]; /* the provenance, taken before getopt_long permutes argv */
} common_args;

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
        {"output", required_argument, NULL, 'o'}, {"name", required_argument, NULL, 'N'},    \
        {"no-store", no_argument, NULL, 'n'}, {"strict", no_argument, NULL, 'x'},            \
        {"json", no_argument, NULL, 'j'}, {"quiet", no_argument, NULL, 'q'},                 \
        {"help", no_argument, NULL, 'h'}

/* The one STORE operand into a->path: CLI_OK or a usage error. */
static int store_operand(const char *cmd, int argc, char **argv, common_args *a)
{
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    a->path = argv[optind];
    return CLI_OK;
}

/* The store and the selection, with the command's exit code on failure. */
static int open_selection(const char *cmd, elsa_context *ctx, const common_args *a,
                          elsa_store **s, elsa_stats_selection **sel)
{
    if (elsa_store_open(ctx, a->path, ELSA_STORE_READ, NULL, s))
        return cli_fail(cmd, ctx);
    if (elsa_stats_selection_alloc(ctx, *s, a->where.n, a->where.cond, sel)) {
        int code = sc_fail(cmd, ctx);
        elsa_store_close(s);
        return code;
    }
    return CLI_OK;
}

/* The result name: --name, else base[-WHERE]; a usage error when it cannot
 * name a result. */
static int result_name(const char *cmd, const common_args *a, const char *base,
                       const elsa_stats_selection *sel, char *name, size_t size)
{
    if (a->name)
        snprintf(name, size, "%s", a->name);
    else
        elsa_stats_result_name(base, sel, name, size);
    if (strlen(name) >= ELSA_STORE_STRING_MAX || strchr(name, '/') || !name[0])
        return cli_usage_error(cmd, "result name '%s': 1 to 255 bytes without '/'", name);
    return CLI_OK;
}

/* " (WHERE)" of a summary line, or "" for every row. */
static const char *where_suffix(const elsa_stats_selection *sel, char *buf, size_t size)
{
    snprintf(buf, size, "%s%s%s", sel->where[0] ? " (" : "", sel->where, sel->where[0] ? ")" : "");
    return buf;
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

typedef struct mean_args {
    common_args a;
    sc_embedding em; /* with -o */
} mean_args;

static int mean_parse(int argc, char **argv, mean_args *m)
{
    const char *cmd = "mean";
    static const struct option longopts[] = {COMMON_LONGOPTS, SC_EMBEDDING_LONGOPTS,
                                             {NULL, 0, NULL, 0}};
    common_args *a = &m->a;
    sc_command_line(argc, argv, a->cmdline, sizeof a->cmdline);
    optind = 1;
    int c;
    while ((c = cli_getopt(argc, argv, "w:o:qh", longopts)) != -1) {
        if (c == 'h') {
            fputs(mean_help, stdout);
            return SC_HELP;
        }
        int code = sc_embedding_option(cmd, c, optarg, &m->em);
        if (code < 0)
            code = parse_common(cmd, c, a);
        if (code)
            return code;
    }
    if (m->em.faces && !a->output)
        return cli_usage_error(cmd, "--report-faces needs -o (the mesh it describes)");
    if (store_operand(cmd, argc, argv, a))
        return CLI_USAGE;
    if (a->output && !elsa_mesh_file_supported(a->output))
        return cli_usage_error(cmd, "-o '%s': unknown mesh format (use .obj, .off, .ply or .stl)",
                               a->output);
    const char *outs[2] = {a->output, m->em.faces};
    return cli_check_outputs(cmd, &a->path, 1, outs, 2);
}

/* What elsa mean computes and reports. */
typedef struct mean_job {
    elsa_store *s;
    elsa_stats_selection *sel;
    elsa_stats_mean *m;
    elsa_embed_result r; /* of the mesh, with -o */
    char name[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
    char row_name[ELSA_STORE_STRING_MAX]; /* of the nearest row */
} mean_job;

/* Realises the mean as a target of the selected rows, written to -o. */
static int mean_embed(const char *cmd, elsa_context *ctx, mean_args *ma, mean_job *j)
{
    const elsa_topology *t = elsa_store_topology(j->s);
    /* the embedder moves its initial angles; the mean's are stored */
    double *beta = malloc(sizeof(double) * (size_t)t->E);
    if (!beta)
        return cli_error(cmd, CLI_IO, "out of memory");
    memcpy(beta, j->m->bending, sizeof(double) * (size_t)t->E);
    elsa_mesh *ref = NULL;
    char note[800];
    int code = CLI_OK;
    if (sc_fix_lengths(ctx, t, NULL, NULL, j->m->lengths, SC_FIX_FAIL, "the mean", note,
                       sizeof note) ||
        elsa_store_row_mesh(ctx, j->s, j->m->nearest_row, &ref) ||
        sc_embedding_open(ctx, &ma->em, j->s, j->sel, ma->a.strict) ||
        sc_embed_write(ctx, &ma->em, t, j->m->lengths, beta, ref->X, ma->a.output, &j->r))
        code = cli_fail(cmd, ctx);
    elsa_mesh_free(&ref);
    free(beta);
    return code;
}

/* The mean of the selection, its mesh with -o, and the stored result. */
static int mean_run(const char *cmd, elsa_context *ctx, mean_args *ma, mean_job *j)
{
    const common_args *a = &ma->a;
    int code = open_selection(cmd, ctx, a, &j->s, &j->sel);
    if (!code)
        code = result_name(cmd, a, "mean", j->sel, j->name, sizeof j->name);
    if (code)
        return code;
    cli_progress prog;
    cli_progress_start(&prog, cmd, a->output ? 2 : 1, a->quiet);
    cli_progress_note(&prog, 0, "mean of %lld row%s", (long long)j->sel->n,
                      j->sel->n == 1 ? "" : "s");
    if (elsa_stats_mean_run(ctx, j->s, j->sel, NULL, &j->m) ||
        elsa_store_row_name(ctx, j->s, j->m->nearest_row, j->row_name, sizeof j->row_name))
        return cli_fail(cmd, ctx);
    if (a->output) {
        cli_progress_note(&prog, 1, "embedding %s", a->output);
        if ((code = mean_embed(cmd, ctx, ma, j)))
            return code;
    }
    elsa_store_close(&j->s);
    cli_progress_step(&prog, prog.total);
    cli_progress_end(&prog);
    mean_write w = {j->name, j->m, j->sel};
    if (!a->no_store && sc_store_results(ctx, a->path, a->cmdline, write_mean, &w))
        return cli_fail(cmd, ctx);
    return CLI_OK;
}

static void mean_json(const common_args *a, const mean_job *j)
{
    const elsa_stats_mean *m = j->m;
    printf("{\"store\": ");
    cli_json_string(stdout, a->path);
    printf(", \"where\": ");
    cli_json_string(stdout, j->sel->where);
    printf(", \"rows\": %lld, \"E\": %d, \"result\": ", (long long)m->n, m->E);
    cli_json_string(stdout, a->no_store ? "" : j->name);
    printf(", \"nearest_row\": %lld, \"nearest_name\": ", (long long)m->nearest_row);
    cli_json_string(stdout, j->row_name);
    printf(", \"nearest_distance\": %.9g, \"seconds\": %.4f", m->nearest_distance, m->seconds);
    if (a->output) {
        printf(", \"output\": ");
        cli_json_string(stdout, a->output);
        printf(", \"quality\": ");
        sc_json_quality(stdout, &j->r);
    }
    printf("}\n");
}

static void mean_text(const common_args *a, const mean_job *j)
{
    const elsa_stats_mean *m = j->m;
    char where[ELSA_STATS_WHERE_MAX + 4];
    printf("mean of %lld row%s%s of %s (E %d) in %.2fs\n", (long long)m->n, m->n == 1 ? "" : "s",
           where_suffix(j->sel, where, sizeof where), a->path, m->E, m->seconds);
    if (!a->no_store)
        printf("  stored: /results/%s (lengths, bending, rows)\n", j->name);
    printf("  nearest row: %s (row %lld) at distance %.6g\n", j->row_name,
           (long long)m->nearest_row, m->nearest_distance);
    if (a->output && (!cli_embed_failed(&j->r) || !a->strict))
        printf("  written: %s\n", a->output);
    if (a->output)
        sc_print_quality(stdout, "embedded", &j->r);
}

int elsa_cmd_mean(int argc, char **argv)
{
    const char *cmd = "mean";
    mean_args ma = {0};
    sc_embedding_init(&ma.em);
    int code = mean_parse(argc, argv, &ma);
    if (code)
        return code == SC_HELP ? CLI_OK : code;
    elsa_context *ctx = elsa_context_alloc();
    mean_job j = {0};
    code = mean_run(cmd, ctx, &ma, &j);
    if (!code && ma.a.json && !ma.a.quiet)
        mean_json(&ma.a, &j);
    else if (!code && !ma.a.quiet)
        mean_text(&ma.a, &j);
    if (!code && ma.a.output)
        code = sc_embed_verdict(cmd, &j.r, ma.a.strict);
    sc_embedding_close(&ma.em);
    elsa_stats_mean_free(&j.m);
    elsa_stats_selection_free(&j.sel);
    elsa_store_close(&j.s);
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

typedef struct pca_args {
    common_args a;
    elsa_stats_pca_options o;
} pca_args;

/* One of pca's own options (c, optarg) into pa: CLI_OK, a usage error, or
 * -1 when c is not one of them. */
static int pca_option(const char *cmd, int c, const char *arg, pca_args *pa)
{
    long v;
    switch (c) {
    case 'k':
        if (sc_parse_int(arg, 1, &v))
            return cli_usage_error(cmd, "--modes '%s': need a whole number in 1..1000000000",
                                   arg);
        pa->o.modes = (int32_t)v;
        return CLI_OK;
    case 'M':
        if (!strcmp(arg, "auto"))
            pa->o.method = ELSA_STATS_PCA_AUTO;
        else if (!strcmp(arg, "gram"))
            pa->o.method = ELSA_STATS_PCA_GRAM;
        else if (!strcmp(arg, "covariance"))
            pa->o.method = ELSA_STATS_PCA_COVARIANCE;
        else
            return cli_usage_error(cmd, "--method '%s': auto, gram or covariance", arg);
        return CLI_OK;
    case 'o':
        return cli_usage_error(cmd, "pca writes into the store; use 'elsa project' or "
                               "'elsa export' for files");
    case 'x':
        return cli_usage_error(cmd, "--strict: pca embeds no mesh");
    default:
        return -1;
    }
}

static int pca_parse(int argc, char **argv, pca_args *pa)
{
    const char *cmd = "pca";
    static const struct option longopts[] = {
        COMMON_LONGOPTS, {"modes", required_argument, NULL, 'k'},
        {"scale-normalise", no_argument, NULL, 's'}, {"scale-normalize", no_argument, NULL, 's'},
        {"method", required_argument, NULL, 'M'}, {NULL, 0, NULL, 0}};
    common_args *a = &pa->a;
    sc_command_line(argc, argv, a->cmdline, sizeof a->cmdline);
    optind = 1;
    int c;
    while ((c = cli_getopt(argc, argv, "w:k:sqh", longopts)) != -1) {
        if (c == 'h') {
            fputs(pca_help, stdout);
            return SC_HELP;
        }
        int code = pca_option(cmd, c, optarg, pa);
        if (code < 0)
            code = parse_common(cmd, c, a);
        if (code)
            return code;
    }
    if (store_operand(cmd, argc, argv, a))
        return CLI_USAGE;
    pa->o.data.scale_normalise = a->scale_normalise;
    /* pca writes no file but the store itself (copy-on-write) */
    return cli_check_outputs(cmd, &a->path, 1, NULL, 0);
}

/* The E x E covariance is rarely what one wants on meshes: says what it costs. */
static void pca_covariance_warning(const pca_args *pa, const elsa_store *s,
                                   const elsa_stats_selection *sel)
{
    const double E = elsa_store_topology(s)->E, gib = E * E * 8 / 1073741824.0;
    if (pa->o.method == ELSA_STATS_PCA_COVARIANCE && gib > 1 && !pa->a.quiet)
        fprintf(stderr, "elsa pca: warning: --method covariance builds the %.0f x %.0f "
                "covariance (%.1f GiB, O(E^3) to decompose); gram needs %lld x %lld\n", E, E,
                gib, (long long)sel->n, (long long)sel->n);
}

/* What elsa pca computes and reports. */
typedef struct pca_job {
    elsa_store *s;
    elsa_stats_selection *sel;
    elsa_stats_pca *p;
    double seconds_store;
    char name[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
} pca_job;

static int pca_run(const char *cmd, elsa_context *ctx, const pca_args *pa, pca_job *j)
{
    const common_args *a = &pa->a;
    int code = open_selection(cmd, ctx, a, &j->s, &j->sel);
    if (!code)
        code = result_name(cmd, a, a->scale_normalise ? "pca-scaled" : "pca", j->sel, j->name,
                           sizeof j->name);
    if (code)
        return code;
    pca_covariance_warning(pa, j->s, j->sel);
    cli_progress prog;
    cli_progress_start(&prog, cmd, a->no_store ? 1 : 2, a->quiet);
    cli_progress_note(&prog, 0, "PCA of %lld rows", (long long)j->sel->n);
    if (elsa_stats_pca_run(ctx, j->s, j->sel, &pa->o, &j->p))
        return sc_fail(cmd, ctx);
    elsa_store_close(&j->s);
    double t = elsa_now();
    if (!a->no_store) {
        cli_progress_note(&prog, 1, "storing /results/%s", j->name);
        pca_write w = {j->name, j->p};
        if (sc_store_results(ctx, a->path, a->cmdline, write_pca, &w))
            return cli_fail(cmd, ctx);
    }
    j->seconds_store = elsa_now() - t;
    cli_progress_step(&prog, prog.total);
    cli_progress_end(&prog);
    return CLI_OK;
}

static const char *pca_method_name(const elsa_stats_pca *p)
{
    return p->method == ELSA_STATS_PCA_GRAM ? "gram" : "covariance";
}

static double pca_gram_gflops(const elsa_stats_pca *p)
{
    return p->seconds_gram > 0 ? p->gram_flops / p->seconds_gram * 1e-9 : 0;
}

/* "[v1, v2, ...]" with format fmt per value. */
static void json_doubles(const char *fmt, const double *v, int32_t n)
{
    printf("[");
    for (int32_t j = 0; j < n; j++) {
        printf("%s", j ? ", " : "");
        printf(fmt, v[j]);
    }
    printf("]");
}

static void pca_json(const common_args *a, const pca_job *j)
{
    const elsa_stats_pca *p = j->p;
    printf("{\"store\": ");
    cli_json_string(stdout, a->path);
    printf(", \"where\": ");
    cli_json_string(stdout, j->sel->where);
    printf(", \"result\": ");
    cli_json_string(stdout, a->no_store ? "" : j->name);
    printf(", \"rows\": %lld, \"E\": %d, \"modes\": %d, \"method\": \"%s\", "
           "\"scale_normalise\": %s, \"total_variance\": %.12g,\n  \"variances\": ",
           (long long)p->n, p->E, p->k, pca_method_name(p), p->scale_normalise ? "true" : "false",
           p->total_variance);
    json_doubles("%.12g", p->variances, p->k);
    printf(",\n  \"explained\": ");
    json_doubles("%.9g", p->explained, p->k);
    printf(",\n  \"cumulative\": ");
    json_doubles("%.9g", p->cumulative, p->k);
    printf(",\n  \"seconds\": {\"read\": %.4f, \"gram\": %.4f, \"eigen\": %.4f, "
           "\"modes\": %.4f, \"bending\": %.4f, \"store\": %.4f, \"total\": %.4f}, "
           "\"gram_gflops\": %.3f}\n", p->seconds_read, p->seconds_gram, p->seconds_eigen,
           p->seconds_modes, p->seconds_bending, j->seconds_store,
           p->seconds_total + j->seconds_store, pca_gram_gflops(p));
}

static void pca_text(const common_args *a, const pca_job *j)
{
    const elsa_stats_pca *p = j->p;
    char where[ELSA_STATS_WHERE_MAX + 4];
    printf("PCA of %lld rows%s x %d edges (%s%s): %d mode%s, total variance %.6g\n",
           (long long)p->n, where_suffix(j->sel, where, sizeof where), p->E, pca_method_name(p),
           p->scale_normalise ? ", scale-normalised" : "", p->k, p->k == 1 ? "" : "s",
           p->total_variance);
    printf("  mode   variance       sd             explained  cumulative\n");
    for (int32_t m = 0; m < p->k && m < 12; m++)
        printf("  %4d   %-13.6g  %-13.6g  %7.3f%%  %8.3f%%\n", m + 1, p->variances[m],
               sqrt(p->variances[m]), 100 * p->explained[m], 100 * p->cumulative[m]);
    if (p->k > 12)
        printf("  ... (%d modes in all; --json lists them)\n", p->k);
    printf("  time: read %.3fs, gram %.3fs (%.2f GFLOP/s), eigen %.3fs, modes %.3fs, "
           "bending %.3fs, store %.3fs\n", p->seconds_read, p->seconds_gram,
           pca_gram_gflops(p), p->seconds_eigen, p->seconds_modes, p->seconds_bending,
           j->seconds_store);
    if (!a->no_store)
        printf("  stored: /results/%s\n", j->name);
}

int elsa_cmd_pca(int argc, char **argv)
{
    const char *cmd = "pca";
    pca_args pa = {0};
    pa.o = elsa_stats_pca_options_default();
    int code = pca_parse(argc, argv, &pa);
    if (code)
        return code == SC_HELP ? CLI_OK : code;
    elsa_context *ctx = elsa_context_alloc();
    pca_job j = {0};
    code = pca_run(cmd, ctx, &pa, &j);
    if (!code && pa.a.json && !pa.a.quiet)
        pca_json(&pa.a, &j);
    else if (!code && !pa.a.quiet)
        pca_text(&pa.a, &j);
    elsa_stats_pca_free(&j.p);
    elsa_stats_selection_free(&j.sel);
    elsa_store_close(&j.s);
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

typedef struct dist_args {
    common_args a;
    sc_by by;
    long nearest;            /* --nearest K, 0 without */
    const char *nearest_out; /* --nearest-output or NULL (stdout) */
    int store;               /* --store */
} dist_args;

/* One of dist's own options (c, optarg) into da: CLI_OK, a usage error, or
 * -1 when c is not one of them. */
static int dist_option(const char *cmd, int c, const char *arg, dist_args *da)
{
    switch (c) {
    case 'K':
        if (sc_parse_int(arg, 1, &da->nearest))
            return cli_usage_error(cmd, "--nearest '%s': need a whole number in 1..1000000000",
                                   arg);
        return CLI_OK;
    case 'O': da->nearest_out = arg; return CLI_OK;
    case 'S': da->store = 1; return CLI_OK;
    case 'x': return cli_usage_error(cmd, "--strict: dist embeds no mesh");
    case 'n': return cli_usage_error(cmd, "--no-store: dist stores nothing unless --store");
    default: return sc_by_option(cmd, c, arg, &da->by);
    }
}

static int dist_parse(int argc, char **argv, dist_args *da)
{
    const char *cmd = "dist";
    static const struct option longopts[] = {
        COMMON_LONGOPTS, {"scale-normalise", no_argument, NULL, 's'},
        {"scale-normalize", no_argument, NULL, 's'}, {"nearest", required_argument, NULL, 'K'},
        {"nearest-output", required_argument, NULL, 'O'}, {"store", no_argument, NULL, 'S'},
        SC_BY_LONGOPTS, {NULL, 0, NULL, 0}};
    common_args *a = &da->a;
    sc_command_line(argc, argv, a->cmdline, sizeof a->cmdline);
    optind = 1;
    int c;
    while ((c = cli_getopt(argc, argv, "w:o:sqh", longopts)) != -1) {
        if (c == 'h') {
            fputs(dist_help, stdout);
            return SC_HELP;
        }
        int code = dist_option(cmd, c, optarg, da);
        if (code < 0)
            code = parse_common(cmd, c, a);
        if (code)
            return code;
    }
    if (store_operand(cmd, argc, argv, a))
        return CLI_USAGE;
    if (!a->output && !da->nearest && !da->store && !da->by.n)
        return cli_usage_error(cmd, "no output given (-o DIST.csv, --nearest K, --store or "
                               "--by LABEL)");
    if (da->nearest_out && !da->nearest)
        return cli_usage_error(cmd, "--nearest-output needs --nearest K");
    if (sc_by_check(cmd, &da->by))
        return CLI_USAGE;
    const char *outs[3] = {a->output, da->nearest_out, da->by.output};
    return cli_check_outputs(cmd, &a->path, 1, outs, 3);
}

/* What elsa dist computes and reports. */
typedef struct dist_job {
    elsa_store *s;
    elsa_stats_selection *sel;
    elsa_stats_data *d;
    sc_retrieval ret;   /* with --by */
    int64_t n, refined; /* rows; near-equal pairs recomputed directly */
    double *D;          /* n x n */
    char **names;       /* n row names */
    double t0;
} dist_job;

static void dist_job_free(dist_job *j)
{
    sc_retrieval_free(&j->ret);
    for (int64_t i = 0; j->names && i < j->n; i++)
        free(j->names[i]);
    free(j->names);
    free(j->D);
    elsa_stats_data_free(&j->d);
    elsa_stats_selection_free(&j->sel);
    elsa_store_close(&j->s);
}

/* The matrix and the names of the selected rows. */
static int dist_alloc(const char *cmd, elsa_context *ctx, dist_job *j)
{
    const int64_t n = j->n;
    j->D = malloc(sizeof(double) * (size_t)(n * n));
    j->names = calloc((size_t)n, sizeof *j->names);
    if (!j->D || !j->names)
        return cli_error(cmd, CLI_IO, "out of memory");
    for (int64_t i = 0; i < n; i++) {
        j->names[i] = malloc(ELSA_STORE_STRING_MAX);
        if (!j->names[i])
            return cli_error(cmd, CLI_IO, "out of memory");
        if (elsa_store_row_name(ctx, j->s, j->sel->rows[i], j->names[i], ELSA_STORE_STRING_MAX))
            return cli_fail(cmd, ctx);
    }
    return CLI_OK;
}

/* The selection, the --by labels and the distance matrix. */
static int dist_matrix(const char *cmd, elsa_context *ctx, const dist_args *da, dist_job *j,
                       cli_progress *prog)
{
    int code = open_selection(cmd, ctx, &da->a, &j->s, &j->sel);
    if (code)
        return code;
    const int64_t n = j->n = j->sel->n;
    if (da->nearest && da->nearest > n - 1)
        return cli_usage_error(cmd, "--nearest %ld: the selection has %lld row%s (at most %lld "
                               "neighbour%s)", da->nearest, (long long)n, n == 1 ? "" : "s",
                               (long long)(n - 1), n - 1 == 1 ? "" : "s");
    if (da->by.n && (code = sc_retrieval_labels(cmd, ctx, j->s, j->sel, &da->by, &j->ret)))
        return code;
    if ((code = dist_alloc(cmd, ctx, j)))
        return code;
    elsa_stats_data_options dopt = elsa_stats_data_options_default();
    dopt.scale_normalise = da->a.scale_normalise;
    cli_progress_start(prog, cmd, 2, da->a.quiet);
    cli_progress_note(prog, 0, "distances of %lld rows", (long long)n);
    if (elsa_stats_data_load(ctx, j->s, j->sel, &dopt, &j->d) ||
        elsa_stats_distance_matrix(ctx, j->d, NULL, j->D, &j->refined))
        return cli_fail(cmd, ctx);
    elsa_store_close(&j->s);
    return CLI_OK;
}

/* The --nearest table: name,rank,neighbour,distance for every row.
 * Returns the exit code. */
static int dist_nearest_write(const char *cmd, elsa_context *ctx, const dist_args *da,
                              const dist_job *j)
{
    const int64_t n = j->n;
    const long K = da->nearest;
    int64_t *ni = malloc(sizeof(int64_t) * (size_t)(n * K));
    double *nd = malloc(sizeof(double) * (size_t)(n * K));
    cli_out out = {0};
    int code = ni && nd ? CLI_OK : cli_error(cmd, CLI_IO, "out of memory");
    if (!code) {
        elsa_stats_nearest(ctx, n, j->D, (int32_t)K, ni, nd);
        if (cli_out_open(ctx, da->nearest_out ? da->nearest_out : "-", &out))
            code = cli_fail(cmd, ctx);
    }
    if (!code) {
        fputs("name,rank,neighbour,distance\n", out.f);
        for (int64_t i = 0; i < n; i++)
            for (long k = 0; k < K; k++) {
                cli_csv_field(out.f, j->names[i]);
                fprintf(out.f, ",%ld,", k + 1);
                cli_csv_field(out.f, j->names[ni[i * K + k]]);
                fprintf(out.f, ",%.17g\n", nd[i * K + k]);
            }
        if (cli_out_commit(ctx, &out))
            code = cli_fail(cmd, ctx);
    }
    cli_out_abort(&out);
    free(ni);
    free(nd);
    return code;
}

/* The matrix as CSV to -o. */
static int dist_matrix_write(elsa_context *ctx, const char *path, const dist_job *j)
{
    cli_out out = {0};
    int rc = cli_out_open(ctx, path, &out);
    if (!rc) {
        cli_matrix_csv(out.f, j->n, j->names, j->D);
        rc = cli_out_commit(ctx, &out);
    }
    cli_out_abort(&out);
    return rc;
}

/* The --by scores, every file asked for, and the stored matrix. */
static int dist_outputs(const char *cmd, elsa_context *ctx, const dist_args *da, dist_job *j)
{
    const common_args *a = &da->a;
    if (da->by.n) {
        const double *mats[1] = {j->D};
        const char *ids[1] = {"edge"};
        const char *labels[1] = {a->scale_normalise ? "edge lengths (scale-normalised)"
                                                    : "edge lengths"};
        int scored = sc_retrieval_score(cmd, ctx, &j->ret, 1, mats, ids, labels);
        if (scored)
            return scored;
    }
    if (a->output && dist_matrix_write(ctx, a->output, j))
        return cli_fail(cmd, ctx);
    int code = da->nearest ? dist_nearest_write(cmd, ctx, da, j) : CLI_OK;
    if (code)
        return code;
    if (da->by.output && sc_retrieval_csv(ctx, da->by.output, &j->ret))
        return cli_fail(cmd, ctx);
    if (da->store) {
        char name[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
        elsa_stats_result_name(a->scale_normalise ? "dist-scaled" : "dist", j->sel, name,
                               sizeof name);
        if (a->name)
            snprintf(name, sizeof name, "%s", a->name);
        dist_write w = {name, j->n, j->D, j->sel, a->scale_normalise};
        if (sc_store_results(ctx, a->path, a->cmdline, write_dist, &w))
            return cli_fail(cmd, ctx);
    }
    return CLI_OK;
}

static void dist_report(const dist_args *da, const dist_job *j)
{
    const common_args *a = &da->a;
    double mx = 0;
    for (int64_t i = 0; i < j->n * j->n; i++)
        mx = j->D[i] > mx ? j->D[i] : mx;
    if (a->json) {
        printf("{\"rows\": %lld, \"scale_normalise\": %s, \"max_distance\": %.12g, "
               "\"refined_pairs\": %lld, \"seconds\": %.4f", (long long)j->n,
               a->scale_normalise ? "true" : "false", mx, (long long)j->refined,
               elsa_now() - j->t0);
        if (da->by.n) {
            printf(", \"retrieval\": ");
            sc_retrieval_json(stdout, &j->ret);
        }
        printf("}\n");
        return;
    }
    char where[ELSA_STATS_WHERE_MAX + 4];
    printf("distances of %lld rows%s%s: max %.6g, %lld near-equal pairs recomputed directly, "
           "%.2fs%s%s\n", (long long)j->n, where_suffix(j->sel, where, sizeof where),
           a->scale_normalise ? ", scale-normalised" : "", mx, (long long)j->refined,
           elsa_now() - j->t0, a->output ? " -> " : "", a->output ? a->output : "");
    if (da->by.n)
        sc_retrieval_print(stdout, &j->ret);
}

int elsa_cmd_dist(int argc, char **argv)
{
    const char *cmd = "dist";
    dist_args da = {0};
    int code = dist_parse(argc, argv, &da);
    if (code)
        return code == SC_HELP ? CLI_OK : code;
    elsa_context *ctx = elsa_context_alloc();
    dist_job j = {0};
    j.t0 = elsa_now();
    cli_progress prog;
    code = dist_matrix(cmd, ctx, &da, &j, &prog);
    if (!code) {
        cli_progress_note(&prog, 1, "writing");
        code = dist_outputs(cmd, ctx, &da, &j);
    }
    if (!code) {
        cli_progress_step(&prog, 2);
        cli_progress_end(&prog);
    }
    /* a CSV on stdout is the output: no summary around it */
    int to_stdout = (da.a.output && !strcmp(da.a.output, "-")) || (da.nearest && !da.nearest_out);
    if (!code && !da.a.quiet && !to_stdout)
        dist_report(&da, &j);
    dist_job_free(&j);
    elsa_context_free(&ctx);
    return code;
}
