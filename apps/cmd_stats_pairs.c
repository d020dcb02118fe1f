/* elsa expr, elsa compare: expression differences over paired subjects, and
 * edge-length against Procrustes distances. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_stats.h"

/* ---- elsa expr ---------------------------------------------------------------- */

static const char *expr_help =
    "usage: elsa expr STORE --from A --to B [--pair-by subject] [--key expression]\n"
    "                 [--where KEY=VALUE]... [--except KEY=VALUE]...\n"
    "                 [-o OUT.obj] [--subject S]\n\n"
    "The average expression change (the paper's Fig. 10): for every subject\n"
    "(rows sharing the --pair-by label) with both a --from and a --to row (by the\n"
    "--key label), the difference of their length vectors (several rows of one\n"
    "kind are averaged); the mean over subjects is stored as\n"
    "/results/expr-A-B[-WHERE] (delta, delta_sd, bending_delta, from_mean,\n"
    "from_bending; attributes kind, pair_by, key, from, to, where, subjects,\n"
    "skipped).  Subjects lacking either label are listed on stderr and skipped.\n"
    "--where and --except choose the rows (a subject held out by --except\n"
    "subject=S can still be the base of --subject S).  With -o the change is\n"
    "realised: added to the mean of the subjects' A shapes, or with --subject S\n"
    "to S's A shape (S need not have a B row: that gives S the expression), and\n"
    "embedded as a statistical target of the A and B rows (embed/target.h;\n"
    "bending targets: the A angles plus the mean angle change), with its edge\n"
    "errors, 'outside' and self-intersections reported.  Lengths that leave the\n"
    "valid set are refused with how far outside they are, unless --clamp or\n"
    "--shrink.\n\n"
    "options:\n"
    "      --from A           the starting label value (e.g. neutral)\n"
    "      --to B             the target label value (e.g. happy)\n"
    "      --pair-by KEY      the label naming the subject (default subject)\n"
    "      --key KEY          the label naming the expression (default expression)\n"
    "  -w, --where KEY=VALUE  use only the rows whose label KEY is VALUE (or one of\n"
    "                         A,B; repeatable): the change of those subjects\n"
    "      --except KEY=VALUE leave these rows out (repeatable, combines with\n"
    "                         --where): e.g. --except subject=s3 --subject s3\n"
    "                         gives s3 the change learnt from the others\n"
    "      --subject S        realise on subject S instead of the mean (S may be\n"
    "                         left out by --where/--except)\n"
    "      --scale F          add F times the change (default 1)\n"
    "  -o, --output FILE      the realised mesh (.obj, .off, .ply, .stl)\n"
    "      --clamp            shorten the longest sides of bad faces to just inside\n"
    "      --shrink           halve the step from the base shape until valid\n"
    "      --name NAME        the result name (default expr-A-B, with the\n"
    "                         --where/--except conditions: expr-A-B-subject!=s3)\n"
    "      --no-store         do not write the result into the store\n"
    "      --strict           do not write the mesh when it is not usable\n"
    SC_EMBEDDING_HELP
    "      --json             the summary as JSON on stdout\n"
    "      --progress         a line per step on stderr with the elapsed time\n"
    "                         (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet            no report on stdout (skipped subjects still go to stderr)\n"
    "  -h, --help             this text\n\n"
    "exit status: 0 ok, 1 usage, 2 bad input (not a store, unknown label or value,\n"
    "no subject with both, unknown --subject, invalid lengths), 3 the embedding is\n"
    "not usable (did not converge, an edge off by more than 50%, bent outside the\n"
    "rows' range or self-intersecting beyond them; written unless --strict), 4 I/O\n"
    "failure.\n";

typedef struct expr_write {
    const char *name;
    const elsa_stats_expression *x;
    const elsa_stats_expression_options *o;
} expr_write;

static int write_expr(elsa_context *ctx, elsa_store *s, const void *data)
{
    const expr_write *w = data;
    const elsa_stats_expression *x = w->x;
    int64_t d1[1] = {x->E};
    int rc = elsa_store_result_write(ctx, s, w->name, "delta", 1, d1, x->delta);
    if (!rc)
        rc = elsa_store_result_write(ctx, s, w->name, "delta_sd", 1, d1, x->delta_sd);
    if (!rc)
        rc = elsa_store_result_write(ctx, s, w->name, "bending_delta", 1, d1, x->bending_delta);
    if (!rc)
        rc = elsa_store_result_write(ctx, s, w->name, "from_mean", 1, d1, x->from_mean);
    if (!rc)
        rc = elsa_store_result_write(ctx, s, w->name, "from_bending", 1, d1, x->from_bending);
    char path[ELSA_STORE_STRING_MAX + 16];
    snprintf(path, sizeof path, "/results/%s", w->name);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "kind", "expr");
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "pair_by", w->o->pair_by);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "key", w->o->key);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "from", w->o->from);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "to", w->o->to);
    char where[ELSA_STATS_WHERE_MAX] = "";
    for (int i = 0; i < w->o->n_where; i++)
        snprintf(where + strlen(where), sizeof where - strlen(where), "%s%s", i ? ";" : "",
                 w->o->where[i]);
    if (!rc)
        rc = elsa_store_attr_set(ctx, s, path, "where", where);
    if (!rc)
        rc = elsa_store_attr_set_double(ctx, s, path, "subjects", (double)x->n_pairs);
    /* the skipped subjects, as text */
    size_t cap = 64;
    for (int64_t i = 0; i < x->n_skipped; i++)
        cap += strlen(x->skipped[i]) + strlen(x->skipped_reason[i]) + 8;
    if (cap > 60000)
        cap = 60000;
    char *text = elsa_malloc(ctx, cap, 1);
    if (!rc && !text)
        rc = ELSA_ENOMEM;
    if (!rc) {
        size_t used = 0;
        for (int64_t i = 0; i < x->n_skipped; i++) {
            int n = snprintf(text + used, cap - used, "%s%s (%s)", i ? ", " : "", x->skipped[i],
                             x->skipped_reason[i]);
            if (n < 0 || (size_t)n >= cap - used)
                break;
            used += (size_t)n;
        }
        rc = elsa_store_attr_set(ctx, s, path, "skipped", text);
    }
    elsa_free(text);
    return rc;
}

typedef struct expr_args {
    elsa_stats_expression_options x;
    sc_where where;
    sc_embedding em;
    const char *path, *subject, *output, *rname;
    int fix, no_store, strict, json, quiet;
    double factor;
    char cmdline[4096]; /* before getopt_long permutes argv */
} expr_args;

/* Parses argv into a: CLI_OK, -1 after --help, or the exit code of a usage
 * error (printed). */
static int expr_parse(int argc, char **argv, expr_args *a)
{
    const char *cmd = "expr";
    static const struct option longopts[] = {
        {"from", required_argument, NULL, 'F'}, {"to", required_argument, NULL, 'T'},
        {"pair-by", required_argument, NULL, 'p'}, {"key", required_argument, NULL, 'K'},
        {"subject", required_argument, NULL, 'S'}, {"scale", required_argument, NULL, 'f'},
        {"output", required_argument, NULL, 'o'}, {"clamp", no_argument, NULL, 'c'},
        {"shrink", no_argument, NULL, 'r'}, {"name", required_argument, NULL, 'N'},
        {"no-store", no_argument, NULL, 'n'}, {"strict", no_argument, NULL, 'x'},
        {"json", no_argument, NULL, 'j'}, {"quiet", no_argument, NULL, 'q'},
        {"where", required_argument, NULL, 'w'}, {"except", required_argument, NULL, SC_OPT_EXCEPT},
        {"help", no_argument, NULL, 'h'}, SC_EMBEDDING_LONGOPTS, {NULL, 0, NULL, 0}};
    int c;
    sc_command_line(argc, argv, a->cmdline, sizeof a->cmdline);
    optind = 1;
    while ((c = cli_getopt(argc, argv, "w:o:qh", longopts)) != -1) {
        switch (c) {
        case 'w':
        case SC_OPT_EXCEPT:
            if (sc_add_where(cmd, &a->where, optarg, c == SC_OPT_EXCEPT))
                return CLI_USAGE;
            break;
        case 'F': a->x.from = optarg; break;
        case 'T': a->x.to = optarg; break;
        case 'p': a->x.pair_by = optarg; break;
        case 'K': a->x.key = optarg; break;
        case 'S': a->subject = optarg; break;
        case 'f': {
            char *end;
            a->factor = strtod(optarg, &end);
            if (end == optarg || *end || !isfinite(a->factor))
                return cli_usage_error(cmd, "--scale '%s': need a number", optarg);
            break;
        }
        case 'o': a->output = optarg; break;
        case 'c':
        case 'r':
            if (sc_set_fix(cmd, &a->fix, c == 'c' ? SC_FIX_CLAMP : SC_FIX_SHRINK))
                return CLI_USAGE;
            break;
        case 'N': a->rname = optarg; break;
        case 'n': a->no_store = 1; break;
        case 'x': a->strict = 1; break;
        case 'j': a->json = 1; break;
        case 'q': a->quiet = 1; break;
        case 'h': fputs(expr_help, stdout); return -1;
        default: {
            int code = sc_embedding_option(cmd, c, optarg, &a->em);
            if (code)
                return code < 0 ? cli_unknown_option(cmd) : code;
        }
        }
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    a->path = argv[optind];
    a->x.n_where = a->where.n;
    a->x.where = a->where.cond;
    return CLI_OK;
}

/* The option combinations and the files, before any work. */
static int expr_check(expr_args *a)
{
    const char *cmd = "expr";
    if (!a->x.from || !a->x.to)
        return cli_usage_error(cmd, "give --from and --to (label values, e.g. --from neutral "
                               "--to happy)");
    if (a->output && !elsa_mesh_file_supported(a->output))
        return cli_usage_error(cmd, "-o '%s': unknown mesh format (use .obj, .off, .ply or .stl)",
                               a->output);
    if (a->subject && !a->output)
        return cli_usage_error(cmd, "--subject realises the change: give -o FILE");
    if (a->em.faces && !a->output)
        return cli_usage_error(cmd, "--report-faces needs -o (the mesh it describes)");
    const char *outs[2] = {a->output, a->em.faces};
    return cli_check_outputs(cmd, &a->path, 1, outs, 2);
}

/* What a run holds; expr_free releases it. */
typedef struct expr_run {
    elsa_context *ctx;
    elsa_store *s;
    elsa_stats_expression *x;
    elsa_stats_examples *ex;
    elsa_stats_selection *used;
    elsa_mesh *ref;
    double *L, *base, *beta;
    elsa_embed_result r;
    cli_progress prog;
    char name[3 * ELSA_STORE_STRING_MAX], note[900];
} expr_run;

static void expr_free(expr_run *u, sc_embedding *em)
{
    elsa_embed_plan_free(&em->emb);
    elsa_stats_examples_free(&u->ex);
    elsa_stats_selection_free(&u->used);
    elsa_mesh_free(&u->ref);
    free(u->L);
    free(u->base);
    free(u->beta);
    elsa_stats_expression_free(&u->x);
    elsa_store_close(&u->s);
    elsa_context_free(&u->ctx);
}

/* The subjects and rows the change left out, on stderr. */
static void expr_print_skipped(const expr_args *a, const elsa_stats_expression *x)
{
    if (x->n_skipped) {
        fprintf(stderr, "elsa expr: skipped %lld %s%s lacking a row: ", (long long)x->n_skipped,
                a->x.pair_by, x->n_skipped == 1 ? "" : "s");
        for (int64_t i = 0; i < x->n_skipped; i++)
            fprintf(stderr, "%s%s (%s)", i ? ", " : "", x->skipped[i], x->skipped_reason[i]);
        fputc('\n', stderr);
    }
    if (x->unlabelled)
        fprintf(stderr, "elsa expr: skipped %lld %s/%s rows without a %s label\n",
                (long long)x->unlabelled, a->x.from, a->x.to, a->x.pair_by);
}

/* The result name (--name or the default) into u->name, checked. */
static int expr_result_name(const expr_args *a, expr_run *u)
{
    if (a->rname)
        snprintf(u->name, sizeof u->name, "%s", a->rname);
    else
        elsa_stats_expression_name(&a->x, u->name, sizeof u->name);
    if (strlen(u->name) >= ELSA_STORE_STRING_MAX || !u->name[0] || strchr(u->name, '/'))
        return cli_usage_error("expr", "result name '%s': 1 to 255 bytes without '/'", u->name);
    return CLI_OK;
}

/* The lengths and angles of the base shape (a subject's or the mean) plus
 * the change, into u->L, u->base and u->beta; *ref_row the base row. */
static int expr_lengths(const expr_args *a, expr_run *u, int32_t E, int64_t *ref_row)
{
    u->L = malloc(sizeof(double) * (size_t)E);
    u->base = malloc(sizeof(double) * (size_t)E);
    u->beta = malloc(sizeof(double) * (size_t)E);
    if (!u->L || !u->base || !u->beta)
        return cli_error("expr", CLI_IO, "out of memory");
    if (a->subject) {
        if (elsa_stats_expression_subject(u->ctx, u->s, &a->x, a->subject, u->base, u->beta,
                                          ref_row))
            return cli_fail("expr", u->ctx);
    } else {
        memcpy(u->base, u->x->from_mean, sizeof(double) * (size_t)E);
        memcpy(u->beta, u->x->from_bending, sizeof(double) * (size_t)E);
    }
    elsa_stats_expression_realise(u->x, u->base, a->factor, u->L, u->beta);
    return CLI_OK;
}

/* Realises the change as a mesh: lengths fixed as --clamp/--shrink allow,
 * embedded as a target of every from and to row, written to -o. */
static int expr_realise(expr_args *a, expr_run *u)
{
    const elsa_topology *t = elsa_store_topology(u->s);
    int64_t ref_row = u->x->from_row[0];
    cli_progress_note(&u->prog, 1, "embedding %s", a->output);
    int code = expr_lengths(a, u, t->E, &ref_row);
    if (code)
        return code;
    char what[600], cond[2 * ELSA_STORE_STRING_MAX + 8];
    snprintf(what, sizeof what, "%s + (%s - %s)", a->subject ? a->subject : "the mean", a->x.to,
             a->x.from);
    snprintf(cond, sizeof cond, "%s=%s,%s", a->x.key, a->x.from, a->x.to);
    const char *conds[1] = {cond};
    if (elsa_stats_selection_alloc(u->ctx, u->s, 1, conds, &u->used) ||
        elsa_stats_examples_alloc(u->ctx, u->s, u->used, 0, 1, &u->ex) ||
        sc_fix_lengths(u->ctx, t, u->base, u->ex, u->L, a->fix, what, u->note, sizeof u->note))
        return cli_fail("expr", u->ctx);
    if (u->note[0])
        fprintf(stderr, "elsa expr: %s: %s\n", what, u->note);
    /* the reference: the same change made in vertex space */
    a->em.strict = a->strict;
    a->em.store = u->s;
    a->em.examples = u->ex;
    if (elsa_store_row_mesh(u->ctx, u->s, ref_row, &u->ref) ||
        elsa_stats_expression_reference(u->ctx, u->s, u->x, a->subject ? ref_row : -1, a->factor,
                                        u->ref->X) ||
        elsa_embed_plan_alloc(u->ctx, t, NULL, &a->em.emb) ||
        sc_embed_write(u->ctx, &a->em, t, u->L, u->beta, u->ref->X, a->output, &u->r))
        return cli_fail("expr", u->ctx);
    return CLI_OK;
}

/* The Euclidean norm of v (n). */
static double norm(int32_t n, const double *v)
{
    double s = 0;
    for (int32_t i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

static void expr_print_json(const expr_args *a, const expr_run *u)
{
    const elsa_stats_expression *x = u->x;
    printf("{\"store\": ");
    cli_json_string(stdout, a->path);
    printf(", \"from\": ");
    cli_json_string(stdout, a->x.from);
    printf(", \"to\": ");
    cli_json_string(stdout, a->x.to);
    printf(", \"pair_by\": ");
    cli_json_string(stdout, a->x.pair_by);
    printf(", \"where\": [");
    for (int i = 0; i < a->where.n; i++) {
        printf("%s", i ? ", " : "");
        cli_json_string(stdout, a->where.cond[i]);
    }
    printf("]");
    printf(", \"subjects\": %lld, \"skipped\": %lld, \"averaged_groups\": %lld, "
           "\"delta_norm\": %.9g, \"delta_sd_norm\": %.9g, \"result\": ",
           (long long)x->n_pairs, (long long)x->n_skipped, (long long)x->multiple,
           norm(x->E, x->delta), norm(x->E, x->delta_sd));
    cli_json_string(stdout, a->no_store ? "" : u->name);
    if (a->output) {
        printf(", \"output\": ");
        cli_json_string(stdout, a->output);
        printf(", \"base\": ");
        cli_json_string(stdout, a->subject ? a->subject : "mean");
        printf(", \"fixed\": %s, \"quality\": ", u->note[0] ? "true" : "false");
        sc_json_quality(stdout, &u->r);
    }
    printf("}\n");
}

static void expr_print_text(const expr_args *a, const expr_run *u)
{
    const elsa_stats_expression *x = u->x;
    printf("%s -> %s over %lld %ss (%lld skipped): |delta| %.6g (per-subject sd %.6g)\n",
           a->x.from, a->x.to, (long long)x->n_pairs, a->x.pair_by, (long long)x->n_skipped,
           norm(x->E, x->delta), norm(x->E, x->delta_sd));
    if (x->multiple)
        printf("  %lld subject%s had several rows of one kind: averaged\n",
               (long long)x->multiple, x->multiple == 1 ? "" : "s");
    if (!a->no_store)
        printf("  stored: /results/%s\n", u->name);
    if (a->output) {
        printf("  realised on %s%s: %s\n", a->subject ? "subject " : "the mean of the ",
               a->subject ? a->subject : a->x.from, a->output);
        sc_print_quality(stdout, "embedded", &u->r);
    }
}

/* Exit 3, with the reason on stderr, when the realised mesh is not usable. */
static int expr_usable(const expr_args *a, const expr_run *u)
{
    if (!a->output || !cli_embed_failed(&u->r))
        return CLI_OK;
    char why[200];
    cli_embed_failure(&u->r, why, sizeof why);
    fprintf(stderr, "elsa expr: the embedding %s%s\n", why,
            a->strict ? "; nothing written (--strict)" : "");
    return CLI_NUMERIC;
}

/* The change, the mesh when asked, the result stored, the report. */
static int expr_run_all(expr_args *a, expr_run *u)
{
    const char *cmd = "expr";
    if (elsa_store_open(u->ctx, a->path, ELSA_STORE_READ, NULL, &u->s))
        return cli_fail(cmd, u->ctx);
    cli_progress_start(&u->prog, cmd, a->output ? 2 : 1, a->quiet);
    cli_progress_note(&u->prog, 0, "%s -> %s change", a->x.from, a->x.to);
    if (elsa_stats_expression_run(u->ctx, u->s, &a->x, &u->x))
        return elsa_context_status(u->ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(u->ctx))
                   : cli_fail(cmd, u->ctx);
    expr_print_skipped(a, u->x);
    int code = expr_result_name(a, u);
    if (!code && a->output)
        code = expr_realise(a, u);
    if (code)
        return code;
    elsa_store_close(&u->s);
    cli_progress_step(&u->prog, u->prog.total);
    cli_progress_end(&u->prog);
    expr_write w = {u->name, u->x, &a->x};
    if (!a->no_store && sc_store_results(u->ctx, a->path, a->cmdline, write_expr, &w))
        return cli_fail(cmd, u->ctx);
    if (a->json && !a->quiet)
        expr_print_json(a, u);
    else if (!a->quiet)
        expr_print_text(a, u);
    return expr_usable(a, u);
}

int elsa_cmd_expr(int argc, char **argv)
{
    expr_args a;
    memset(&a, 0, sizeof a);
    a.x = elsa_stats_expression_options_default();
    sc_embedding_init(&a.em);
    a.fix = SC_FIX_FAIL;
    a.factor = 1;
    int code = expr_parse(argc, argv, &a);
    if (!code)
        code = expr_check(&a);
    if (code)
        return code < 0 ? CLI_OK : code;
    expr_run u;
    memset(&u, 0, sizeof u);
    u.ctx = elsa_context_alloc();
    code = expr_run_all(&a, &u);
    expr_free(&u, &a.em);
    return code;
}

/* ---- elsa compare -------------------------------------------------------------------- */

static const char *compare_help =
    "usage: elsa compare STORE [--where KEY=VALUE]... [options]\n\n"
    "Compares edge-length distances with Procrustes distances for the same rows:\n"
    "the Euclidean distances of the (by default scale-normalised, the paper's\n"
    "Eq. 12) length vectors against the Procrustes distances of the stored\n"
    "vertex positions (full Procrustes by default; procrustes/distance.h).\n"
    "Reports the Pearson and Spearman correlations of the n (n - 1) / 2 pairs, a\n"
    "Mantel test (seeded permutations of rows and columns; p one-sided) and the\n"
    "nearest-neighbour agreement (rows whose nearest other row is the same under\n"
    "both: the two distances agreeing, not either one being right).  With --by\n"
    "LABEL, how well each distance finds rows of the same label: e.g. --by\n"
    "subject and --by pose tell a pose-invariant distance from a pose-sensitive\n"
    "one.\n\n"
    "options:\n"
    "  -w, --where KEY=VALUE     select rows by label (repeatable)\n"
    "      --except KEY=VALUE    leave out the rows whose label KEY is VALUE (or one\n"
    "                            of A,B); repeatable, combines with --where\n"
    "      --no-scale-normalise  raw lengths (then compare with size-and-shape)\n"
    "      --type T              full (default), partial, riemannian,\n"
    "                            size-and-shape or rms\n"
    "      --reflect             allow reflections in the Procrustes fits\n"
    "      --permutations N      Mantel permutations (default 999; 0: no test, p = 1)\n"
    "      --seed S              permutation seed (default 1)\n"
    "      --pearson             Mantel on the values (default: on the ranks)\n"
    "      --edge-output FILE    the edge-length distance matrix (CSV)\n"
    "      --procrustes-output FILE  the Procrustes distance matrix (CSV)\n"
    SC_BY_HELP
    "      --json                the summary as JSON on stdout (with --by:\n"
    "                            \"retrieval\")\n"
    "      --progress            a line per step on stderr with the elapsed time\n"
    "                            (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet               no summary, no progress\n"
    "  -h, --help                this text\n\n"
    "Memory: the positions of the selected rows (n V 3 doubles) and (3n)^2 for\n"
    "the Procrustes cross products.\n\n"
    "exit status: 0 ok, 1 usage, 2 bad input (not a store, unknown label, fewer\n"
    "than 3 rows, a --by label whose values are all distinct), 3 a Procrustes fit\n"
    "failed, 4 I/O failure.\n";

static int write_matrix(elsa_context *ctx, const char *path, int64_t n, char **names,
                        const double *D)
{
    cli_out o = {0};
    int rc = cli_out_open(ctx, path, &o);
    if (rc)
        return rc;
    cli_matrix_csv(o.f, n, names, D);
    rc = cli_out_commit(ctx, &o);
    cli_out_abort(&o);
    return rc;
}

typedef struct compare_args {
    sc_where where;
    sc_by by;
    const char *path, *eout, *pout;
    int scale, reflect, pearson, json, quiet, type;
    long perms, seed;
} compare_args;

/* Parses argv into a: CLI_OK, -1 after --help, or the exit code of a usage
 * error (printed). */
static int compare_parse(int argc, char **argv, compare_args *a)
{
    const char *cmd = "compare";
    static const struct option longopts[] = {
        {"where", required_argument, NULL, 'w'}, {"except", required_argument, NULL, SC_OPT_EXCEPT},
        {"no-scale-normalise", no_argument, NULL, 'U'},
        {"no-scale-normalize", no_argument, NULL, 'U'}, {"type", required_argument, NULL, 'T'},
        {"reflect", no_argument, NULL, 'r'}, {"permutations", required_argument, NULL, 'P'},
        {"seed", required_argument, NULL, 'S'}, {"pearson", no_argument, NULL, 'p'},
        {"edge-output", required_argument, NULL, 'E'},
        {"procrustes-output", required_argument, NULL, 'R'}, {"json", no_argument, NULL, 'j'},
        {"quiet", no_argument, NULL, 'q'}, {"help", no_argument, NULL, 'h'},
        SC_BY_LONGOPTS, {NULL, 0, NULL, 0}};
    int c;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "w:qh", longopts)) != -1) {
        switch (c) {
        case 'w':
        case SC_OPT_EXCEPT:
            if (sc_add_where(cmd, &a->where, optarg, c == SC_OPT_EXCEPT))
                return CLI_USAGE;
            break;
        case 'U': a->scale = 0; break;
        case 'T':
            a->type = elsa_procrustes_type_parse(optarg);
            if (a->type < 0)
                return cli_usage_error(cmd, "--type '%s': full, partial, riemannian, "
                                       "size-and-shape or rms", optarg);
            break;
        case 'r': a->reflect = 1; break;
        case 'P':
            if (sc_parse_int(optarg, 0, &a->perms))
                return cli_usage_error(cmd, "--permutations '%s': need a whole number in "
                                       "0..1000000000", optarg);
            break;
        case 'S':
            if (sc_parse_int(optarg, 0, &a->seed))
                return cli_usage_error(cmd, "--seed '%s': need a whole number "
                                       "in 0..1000000000", optarg);
            break;
        case 'p': a->pearson = 1; break;
        case 'E': a->eout = optarg; break;
        case 'R': a->pout = optarg; break;
        case 'j': a->json = 1; break;
        case 'q': a->quiet = 1; break;
        case 'h': fputs(compare_help, stdout); return -1;
        default: {
            int code = sc_by_option(cmd, c, optarg, &a->by);
            if (code)
                return code < 0 ? cli_unknown_option(cmd) : code;
        }
        }
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    a->path = argv[optind];
    return CLI_OK;
}

/* The option combinations and the files, before any work. */
static int compare_check(compare_args *a)
{
    if (sc_by_check("compare", &a->by))
        return CLI_USAGE;
    const char *outs[3] = {a->eout, a->pout, a->by.output};
    return cli_check_outputs("compare", &a->path, 1, outs, 3);
}

/* What a run holds; compare_free releases it. */
typedef struct compare_run {
    elsa_context *ctx;
    elsa_store *s;
    elsa_stats_selection *sel;
    elsa_stats_data *d;
    elsa_procrustes_set *ps;
    double *A, *B, *X; /* n x n edge-length and Procrustes distances, V x 3 positions */
    char **names;      /* n row names */
    int64_t n;
    sc_retrieval ret;
    cli_progress prog;
    elsa_stats_comparison cr;
    double t0, t_edge, t_proc;
    char pname[64]; /* "full Procrustes": a retrieval name, outlives ret */
} compare_run;

static void compare_free(compare_run *u)
{
    sc_retrieval_free(&u->ret);
    if (u->names)
        for (int64_t i = 0; i < u->n; i++)
            free(u->names[i]);
    free(u->names);
    free(u->A);
    free(u->B);
    free(u->X);
    elsa_procrustes_set_free(&u->ps);
    elsa_stats_data_free(&u->d);
    elsa_stats_selection_free(&u->sel);
    elsa_store_close(&u->s);
    elsa_context_free(&u->ctx);
}

/* The selected rows (3 or more), their --by labels, names and buffers. */
static int compare_select(const compare_args *a, compare_run *u)
{
    const char *cmd = "compare";
    if (elsa_store_open(u->ctx, a->path, ELSA_STORE_READ, NULL, &u->s))
        return cli_fail(cmd, u->ctx);
    if (elsa_stats_selection_alloc(u->ctx, u->s, a->where.n, a->where.cond, &u->sel))
        return elsa_context_status(u->ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(u->ctx))
                   : cli_fail(cmd, u->ctx);
    const int64_t n = u->n = u->sel->n;
    if (n < 3)
        return cli_error(cmd, CLI_INPUT, "%s: the selection has %lld row%s; comparing needs 3 "
                         "or more", a->path, (long long)n, n == 1 ? "" : "s");
    int code;
    if (a->by.n && (code = sc_retrieval_labels(cmd, u->ctx, u->s, u->sel, &a->by, &u->ret)))
        return code;
    u->A = malloc(sizeof(double) * (size_t)(n * n));
    u->B = malloc(sizeof(double) * (size_t)(n * n));
    u->X = malloc(sizeof(double) * 3 * (size_t)elsa_store_V(u->s));
    u->names = calloc((size_t)n, sizeof *u->names);
    if (!u->A || !u->B || !u->X || !u->names)
        return cli_error(cmd, CLI_IO, "out of memory");
    for (int64_t i = 0; i < n; i++) {
        u->names[i] = malloc(ELSA_STORE_STRING_MAX);
        if (!u->names[i])
            return cli_error(cmd, CLI_IO, "out of memory");
        if (elsa_store_row_name(u->ctx, u->s, u->sel->rows[i], u->names[i],
                                ELSA_STORE_STRING_MAX))
            return cli_fail(cmd, u->ctx);
    }
    return CLI_OK;
}

/* The edge-length distances into u->A, the Procrustes distances into u->B. */
static int compare_distances(const compare_args *a, compare_run *u)
{
    const int64_t n = u->n;
    cli_progress_note(&u->prog, 0, "edge-length distances");
    elsa_stats_data_options dopt = elsa_stats_data_options_default();
    dopt.scale_normalise = a->scale;
    if (elsa_stats_data_load(u->ctx, u->s, u->sel, &dopt, &u->d) ||
        elsa_stats_distance_matrix(u->ctx, u->d, NULL, u->A, NULL))
        return cli_fail("compare", u->ctx);
    elsa_stats_data_free(&u->d);
    u->t_edge = elsa_now() - u->t0;
    double t1 = elsa_now();
    if (elsa_procrustes_set_alloc(u->ctx, n, elsa_store_V(u->s), 3, &u->ps))
        return cli_fail("compare", u->ctx);
    cli_progress_note(&u->prog, 1, "reading positions");
    for (int64_t i = 0; i < n; i++) {
        if (elsa_store_row(u->ctx, u->s, ELSA_STORE_POSITIONS, u->sel->rows[i], u->X) ||
            elsa_procrustes_set_put(u->ctx, u->ps, i, u->X))
            return cli_fail("compare", u->ctx);
        cli_progress_step(&u->prog, 2 + i);
    }
    cli_progress_note(&u->prog, n + 1, "%s Procrustes distances",
                      elsa_procrustes_type_name(a->type));
    if (elsa_procrustes_distance_matrix(u->ctx, u->ps, a->type, a->reflect, u->B))
        return cli_fail("compare", u->ctx);
    elsa_procrustes_set_free(&u->ps);
    u->t_proc = elsa_now() - t1;
    return CLI_OK;
}

/* The correlations, the Mantel test and the retrieval scores. */
static int compare_score(const compare_args *a, compare_run *u)
{
    cli_progress_note(&u->prog, u->n + 2, "correlations, Mantel test%s",
                      a->by.n ? ", retrieval" : "");
    if (elsa_stats_compare(u->ctx, u->n, u->A, u->B, a->perms, (uint64_t)a->seed, !a->pearson,
                           &u->cr))
        return cli_fail("compare", u->ctx);
    cli_progress_step(&u->prog, u->n + 3);
    cli_progress_end(&u->prog);
    snprintf(u->pname, sizeof u->pname, "%s Procrustes", elsa_procrustes_type_name(a->type));
    if (!a->by.n)
        return CLI_OK;
    const double *mats[2] = {u->A, u->B};
    const char *ids[2] = {"edge", "procrustes"};
    const char *labels[2] = {a->scale ? "edge lengths (scale-normalised)" : "edge lengths",
                             u->pname};
    return sc_retrieval_score("compare", u->ctx, &u->ret, 2, mats, ids, labels);
}

/* The matrices and the retrieval scores as CSV, where asked. */
static int compare_write(const compare_args *a, compare_run *u)
{
    if ((a->eout && write_matrix(u->ctx, a->eout, u->n, u->names, u->A)) ||
        (a->pout && write_matrix(u->ctx, a->pout, u->n, u->names, u->B)) ||
        (a->by.output && sc_retrieval_csv(u->ctx, a->by.output, &u->ret)))
        return cli_fail("compare", u->ctx);
    return CLI_OK;
}

static void compare_print_json(const compare_args *a, const compare_run *u)
{
    const elsa_stats_comparison *cr = &u->cr;
    printf("{\"store\": ");
    cli_json_string(stdout, a->path);
    printf(", \"where\": ");
    cli_json_string(stdout, u->sel->where);
    printf(", \"rows\": %lld, \"pairs\": %lld, \"edge\": \"%s\", \"procrustes\": \"%s\", "
           "\"reflect\": %s, \"pearson\": %.9g, \"spearman\": %.9g, \"mantel\": {\"on\": "
           "\"%s\", \"r\": %.9g, \"p\": %.9g, \"permutations\": %ld, \"seed\": %ld}, "
           "\"nearest_agreement\": %.9g, \"nearest_same\": %lld, \"seconds\": {\"edge\": "
           "%.4f, \"procrustes\": %.4f, \"total\": %.4f}",
           (long long)u->n, (long long)cr->pairs, a->scale ? "scale-normalised" : "raw",
           elsa_procrustes_type_name(a->type), a->reflect ? "true" : "false", cr->pearson,
           cr->spearman, a->pearson ? "values" : "ranks", cr->mantel_r, cr->mantel_p, a->perms,
           a->seed, cr->nearest_agreement, (long long)cr->nearest_same, u->t_edge, u->t_proc,
           elsa_now() - u->t0);
    if (a->by.n) {
        printf(", \"retrieval\": ");
        sc_retrieval_json(stdout, &u->ret);
    }
    printf("}\n");
}

static void compare_print_text(const compare_args *a, const compare_run *u)
{
    const elsa_stats_comparison *cr = &u->cr;
    const char *where = u->sel->where;
    printf("%lld rows%s%s%s: %s edge-length distances vs %s Procrustes distances%s\n",
           (long long)u->n, where[0] ? " (" : "", where, where[0] ? ")" : "",
           a->scale ? "scale-normalised" : "raw", elsa_procrustes_type_name(a->type),
           a->reflect ? " (reflections allowed)" : "");
    printf("  pearson %.4f  spearman %.4f over %lld pairs\n", cr->pearson, cr->spearman,
           (long long)cr->pairs);
    printf("  mantel (%s): r %.4f, p %.4g from %ld permutations (seed %ld)\n",
           a->pearson ? "values" : "ranks", cr->mantel_r, cr->mantel_p, a->perms, a->seed);
    printf("  nearest neighbour agreement: %lld of %lld rows (%.1f%%)\n",
           (long long)cr->nearest_same, (long long)u->n, 100 * cr->nearest_agreement);
    if (a->by.n)
        sc_retrieval_print(stdout, &u->ret);
    printf("  time: edge lengths %.2fs, procrustes %.2fs\n", u->t_edge, u->t_proc);
}

int elsa_cmd_compare(int argc, char **argv)
{
    compare_args a;
    memset(&a, 0, sizeof a);
    a.scale = 1;
    a.type = ELSA_PROCRUSTES_FULL;
    a.perms = 999;
    a.seed = 1;
    int code = compare_parse(argc, argv, &a);
    if (!code)
        code = compare_check(&a);
    if (code)
        return code < 0 ? CLI_OK : code;
    compare_run u;
    memset(&u, 0, sizeof u);
    u.ctx = elsa_context_alloc();
    u.t0 = elsa_now();
    code = compare_select(&a, &u);
    if (!code) {
        cli_progress_start(&u.prog, "compare", u.n + 3, a.quiet);
        code = compare_distances(&a, &u);
    }
    if (!code)
        code = compare_score(&a, &u);
    if (!code)
        code = compare_write(&a, &u);
    if (!code && a.json && !a.quiet)
        compare_print_json(&a, &u);
    else if (!code && !a.quiet)
        compare_print_text(&a, &u);
    compare_free(&u);
    return code;
}
