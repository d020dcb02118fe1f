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

int elsa_cmd_expr(int argc, char **argv)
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
    elsa_stats_expression_options o = elsa_stats_expression_options_default();
    sc_where where = {0};
    sc_embedding em;
    sc_embedding_init(&em);
    const char *subject = NULL, *output = NULL, *rname = NULL;
    int fix = SC_FIX_FAIL, no_store = 0, strict = 0, json = 0, quiet = 0, c;
    double factor = 1;
    char cmdline[4096]; /* before getopt_long permutes argv */
    sc_command_line(argc, argv, cmdline, sizeof cmdline);
    optind = 1;
    while ((c = cli_getopt(argc, argv, "w:o:qh", longopts)) != -1) {
        switch (c) {
        case 'w':
        case SC_OPT_EXCEPT:
            if (sc_add_where(cmd, &where, optarg, c == SC_OPT_EXCEPT))
                return CLI_USAGE;
            break;
        case 'F': o.from = optarg; break;
        case 'T': o.to = optarg; break;
        case 'p': o.pair_by = optarg; break;
        case 'K': o.key = optarg; break;
        case 'S': subject = optarg; break;
        case 'f': {
            char *end;
            factor = strtod(optarg, &end);
            if (end == optarg || *end || !isfinite(factor))
                return cli_usage_error(cmd, "--scale '%s': need a number", optarg);
            break;
        }
        case 'o': output = optarg; break;
        case 'c':
        case 'r':
            if (sc_set_fix(cmd, &fix, c == 'c' ? SC_FIX_CLAMP : SC_FIX_SHRINK))
                return CLI_USAGE;
            break;
        case 'N': rname = optarg; break;
        case 'n': no_store = 1; break;
        case 'x': strict = 1; break;
        case 'j': json = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(expr_help, stdout); return CLI_OK;
        default: {
            int code = sc_embedding_option(cmd, c, optarg, &em);
            if (code)
                return code < 0 ? cli_unknown_option(cmd) : code;
        }
        }
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    o.n_where = where.n;
    o.where = where.cond;
    if (!o.from || !o.to)
        return cli_usage_error(cmd, "give --from and --to (label values, e.g. --from neutral "
                               "--to happy)");
    if (output && !elsa_mesh_file_supported(output))
        return cli_usage_error(cmd, "-o '%s': unknown mesh format (use .obj, .off, .ply or .stl)",
                               output);
    if (subject && !output)
        return cli_usage_error(cmd, "--subject realises the change: give -o FILE");
    if (em.faces && !output)
        return cli_usage_error(cmd, "--report-faces needs -o (the mesh it describes)");
    const char *path = argv[optind];
    {
        const char *outs[2] = {output, em.faces};
        int checked = cli_check_outputs(cmd, &path, 1, outs, 2);
        if (checked)
            return checked;
    }
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    elsa_stats_expression *x = NULL;
    elsa_stats_examples *ex = NULL;
    elsa_stats_selection *used = NULL;
    elsa_mesh *ref = NULL;
    double *L = NULL, *base = NULL, *beta = NULL;
    elsa_embed_result r;
    memset(&r, 0, sizeof r);
    char name[3 * ELSA_STORE_STRING_MAX], note[900] = "";
    int code = CLI_OK;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    cli_progress prog;
    cli_progress_start(&prog, cmd, output ? 2 : 1, quiet);
    cli_progress_note(&prog, 0, "%s -> %s change", o.from, o.to);
    if (elsa_stats_expression_run(ctx, s, &o, &x)) {
        code = elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                   : cli_fail(cmd, ctx);
        goto done;
    }
    if (x->n_skipped) {
        fprintf(stderr, "elsa expr: skipped %lld %s%s lacking a row: ", (long long)x->n_skipped,
                o.pair_by, x->n_skipped == 1 ? "" : "s");
        for (int64_t i = 0; i < x->n_skipped; i++)
            fprintf(stderr, "%s%s (%s)", i ? ", " : "", x->skipped[i], x->skipped_reason[i]);
        fputc('\n', stderr);
    }
    if (x->unlabelled)
        fprintf(stderr, "elsa expr: skipped %lld %s/%s rows without a %s label\n",
                (long long)x->unlabelled, o.from, o.to, o.pair_by);
    if (rname) {
        snprintf(name, sizeof name, "%s", rname);
    } else { /* labels may hold '/', a result name may not */
        snprintf(name, sizeof name, "expr-%s-%s", o.from, o.to);
        for (int i = 0; i < where.n; i++) /* as elsa_stats_result_name joins them */
            snprintf(name + strlen(name), sizeof name - strlen(name), "%s%s", i ? ";" : "-",
                     where.cond[i]);
        for (char *q = name; *q; q++)
            if (*q == '/')
                *q = '_';
    }
    if (strlen(name) >= ELSA_STORE_STRING_MAX || !name[0] || strchr(name, '/')) {
        code = cli_usage_error(cmd, "result name '%s': 1 to 255 bytes without '/'", name);
        goto done;
    }
    const elsa_topology *t = elsa_store_topology(s);
    const int32_t E = t->E;
    int64_t ref_row = x->from_row[0];
    if (output) {
        cli_progress_note(&prog, 1, "embedding %s", output);
        L = malloc(sizeof(double) * (size_t)E);
        base = malloc(sizeof(double) * (size_t)E);
        beta = malloc(sizeof(double) * (size_t)E);
        if (!L || !base || !beta) {
            code = cli_error(cmd, CLI_IO, "out of memory");
            goto done;
        }
        if (subject) {
            if (elsa_stats_expression_subject(ctx, s, &o, subject, base, beta, &ref_row)) {
                code = cli_fail(cmd, ctx);
                goto done;
            }
        } else {
            memcpy(base, x->from_mean, sizeof(double) * (size_t)E);
            memcpy(beta, x->from_bending, sizeof(double) * (size_t)E);
        }
        for (int32_t e = 0; e < E; e++) {
            L[e] = base[e] + factor * x->delta[e];
            if (!isnan(beta[e]))
                beta[e] = elsa_interp_unwrap(beta[e] + factor * x->bending_delta[e], 0.0);
        }
        char what[600], cond[2 * ELSA_STORE_STRING_MAX + 8];
        snprintf(what, sizeof what, "%s + (%s - %s)", subject ? subject : "the mean", o.to,
                 o.from);
        /* the examples: every from and to row */
        snprintf(cond, sizeof cond, "%s=%s,%s", o.key, o.from, o.to);
        const char *conds[1] = {cond};
        if (elsa_stats_selection_alloc(ctx, s, 1, conds, &used) ||
            elsa_stats_examples_alloc(ctx, s, used, 0, 1, &ex)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        if (sc_fix_lengths(ctx, t, base, ex, L, fix, what, note, sizeof note)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        if (note[0])
            fprintf(stderr, "elsa expr: %s: %s\n", what, note);
        /* the reference: the same change made in vertex space */
        em.strict = strict;
        em.store = s;
        em.examples = ex;
        if (elsa_store_row_mesh(ctx, s, ref_row, &ref) ||
            elsa_stats_expression_reference(ctx, s, x, subject ? ref_row : -1, factor, ref->X) ||
            elsa_embedder_alloc(ctx, t, NULL, &em.emb) ||
            sc_embed_write(ctx, &em, t, L, beta, ref->X, output, &r)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    elsa_store_close(&s);
    cli_progress_step(&prog, prog.total);
    cli_progress_end(&prog);
    if (!no_store) {
        expr_write w = {name, x, &o};
        if (sc_store_results(ctx, path, cmdline, write_expr, &w)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    double dn = 0, dsd = 0;
    for (int32_t e = 0; e < E; e++) {
        dn += x->delta[e] * x->delta[e];
        dsd += x->delta_sd[e] * x->delta_sd[e];
    }
    if (json && !quiet) {
        printf("{\"store\": ");
        cli_json_string(stdout, path);
        printf(", \"from\": ");
        cli_json_string(stdout, o.from);
        printf(", \"to\": ");
        cli_json_string(stdout, o.to);
        printf(", \"pair_by\": ");
        cli_json_string(stdout, o.pair_by);
        printf(", \"where\": [");
        for (int i = 0; i < where.n; i++) {
            printf("%s", i ? ", " : "");
            cli_json_string(stdout, where.cond[i]);
        }
        printf("]");
        printf(", \"subjects\": %lld, \"skipped\": %lld, \"averaged_groups\": %lld, "
               "\"delta_norm\": %.9g, \"delta_sd_norm\": %.9g, \"result\": ",
               (long long)x->n_pairs, (long long)x->n_skipped, (long long)x->multiple, sqrt(dn),
               sqrt(dsd));
        cli_json_string(stdout, no_store ? "" : name);
        if (output) {
            printf(", \"output\": ");
            cli_json_string(stdout, output);
            printf(", \"base\": ");
            cli_json_string(stdout, subject ? subject : "mean");
            printf(", \"fixed\": %s, \"quality\": ", note[0] ? "true" : "false");
            sc_json_quality(stdout, &r);
        }
        printf("}\n");
    } else if (!quiet) {
        printf("%s -> %s over %lld %ss (%lld skipped): |delta| %.6g (per-subject sd %.6g)\n",
               o.from, o.to, (long long)x->n_pairs, o.pair_by, (long long)x->n_skipped,
               sqrt(dn), sqrt(dsd));
        if (x->multiple)
            printf("  %lld subject%s had several rows of one kind: averaged\n",
                   (long long)x->multiple, x->multiple == 1 ? "" : "s");
        if (!no_store)
            printf("  stored: /results/%s\n", name);
        if (output) {
            printf("  realised on %s%s: %s\n", subject ? "subject " : "the mean of the ",
                   subject ? subject : o.from, output);
            sc_print_quality(stdout, "embedded", &r);
        }
    }
    code = output && cli_embed_failed(&r) ? CLI_NUMERIC : CLI_OK;
    if (output && cli_embed_failed(&r)) {
        char why[200];
        cli_embed_failure(&r, why, sizeof why);
        fprintf(stderr, "elsa expr: the embedding %s%s\n", why,
                strict ? "; nothing written (--strict)" : "");
    }
done:
    elsa_embedder_free(&em.emb);
    elsa_stats_examples_free(&ex);
    elsa_stats_selection_free(&used);
    elsa_mesh_free(&ref);
    free(L);
    free(base);
    free(beta);
    elsa_stats_expression_free(&x);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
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

int elsa_cmd_compare(int argc, char **argv)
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
    sc_where where = {0};
    sc_by by = {0};
    sc_retrieval ret = {0};
    const char *eout = NULL, *pout = NULL;
    int scale = 1, reflect = 0, pearson = 0, json = 0, quiet = 0, c;
    int type = ELSA_PROCRUSTES_FULL;
    long perms = 999, seed = 1;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "w:qh", longopts)) != -1) {
        switch (c) {
        case 'w':
        case SC_OPT_EXCEPT:
            if (sc_add_where(cmd, &where, optarg, c == SC_OPT_EXCEPT))
                return CLI_USAGE;
            break;
        case 'U': scale = 0; break;
        case 'T':
            type = elsa_procrustes_type_parse(optarg);
            if (type < 0)
                return cli_usage_error(cmd, "--type '%s': full, partial, riemannian, "
                                       "size-and-shape or rms", optarg);
            break;
        case 'r': reflect = 1; break;
        case 'P':
            if (sc_parse_int(optarg, 0, &perms))
                return cli_usage_error(cmd, "--permutations '%s': need a whole number in "
                                       "0..1000000000", optarg);
            break;
        case 'S':
            if (sc_parse_int(optarg, 0, &seed))
                return cli_usage_error(cmd, "--seed '%s': need a whole number "
                                       "in 0..1000000000", optarg);
            break;
        case 'p': pearson = 1; break;
        case 'E': eout = optarg; break;
        case 'R': pout = optarg; break;
        case 'j': json = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(compare_help, stdout); return CLI_OK;
        default: {
            int code = sc_by_option(cmd, c, optarg, &by);
            if (code)
                return code < 0 ? cli_unknown_option(cmd) : code;
        }
        }
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    if (sc_by_check(cmd, &by))
        return CLI_USAGE;
    const char *path = argv[optind];
    {
        const char *outs[3] = {eout, pout, by.output};
        int checked = cli_check_outputs(cmd, &path, 1, outs, 3);
        if (checked)
            return checked;
    }
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    elsa_stats_selection *sel = NULL;
    elsa_stats_data *d = NULL;
    elsa_procrustes_set *ps = NULL;
    double *A = NULL, *B = NULL, *X = NULL;
    char **names = NULL;
    int64_t n = 0;
    int code = CLI_OK;
    double t0 = elsa_now(), t_edge = 0, t_proc = 0;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    if (elsa_stats_selection_alloc(ctx, s, where.n, where.cond, &sel)) {
        code = elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                   : cli_fail(cmd, ctx);
        goto done;
    }
    n = sel->n;
    if (n < 3) {
        code = cli_error(cmd, CLI_INPUT, "%s: the selection has %lld row%s; comparing needs 3 or "
                         "more", path, (long long)n, n == 1 ? "" : "s");
        goto done;
    }
    if (by.n && (code = sc_retrieval_labels(cmd, ctx, s, sel, &by, &ret)))
        goto done;
    const int32_t V = elsa_store_V(s);
    A = malloc(sizeof(double) * (size_t)(n * n));
    B = malloc(sizeof(double) * (size_t)(n * n));
    X = malloc(sizeof(double) * 3 * (size_t)V);
    names = calloc((size_t)n, sizeof *names);
    if (!A || !B || !X || !names) {
        code = cli_error(cmd, CLI_IO, "out of memory");
        goto done;
    }
    for (int64_t i = 0; i < n; i++) {
        names[i] = malloc(ELSA_STORE_STRING_MAX);
        if (!names[i] ||
            elsa_store_row_name(ctx, s, sel->rows[i], names[i], ELSA_STORE_STRING_MAX)) {
            code = names[i] ? cli_fail(cmd, ctx) : cli_error(cmd, CLI_IO, "out of memory");
            goto done;
        }
    }
    cli_progress prog;
    cli_progress_start(&prog, cmd, n + 3, quiet);
    cli_progress_note(&prog, 0, "edge-length distances");
    elsa_stats_data_options dopt = elsa_stats_data_options_default();
    dopt.scale_normalise = scale;
    if (elsa_stats_data_load(ctx, s, sel, &dopt, &d) ||
        elsa_stats_distance_matrix(ctx, d, NULL, A, NULL)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    elsa_stats_data_free(&d);
    t_edge = elsa_now() - t0;
    double t1 = elsa_now();
    if (elsa_procrustes_set_alloc(ctx, n, V, 3, &ps)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    cli_progress_note(&prog, 1, "reading positions");
    for (int64_t i = 0; i < n; i++) {
        if (elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, sel->rows[i], X) ||
            elsa_procrustes_set_put(ctx, ps, i, X)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        cli_progress_step(&prog, 2 + i);
    }
    cli_progress_note(&prog, n + 1, "%s Procrustes distances", elsa_procrustes_type_name(type));
    if (elsa_procrustes_distance_matrix(ctx, ps, type, reflect, B)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    elsa_procrustes_set_free(&ps);
    t_proc = elsa_now() - t1;
    cli_progress_note(&prog, n + 2, "correlations, Mantel test%s", by.n ? ", retrieval" : "");
    elsa_stats_comparison cr;
    if (elsa_stats_compare(ctx, n, A, B, perms, (uint64_t)seed, !pearson, &cr)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    cli_progress_step(&prog, n + 3);
    cli_progress_end(&prog);
    const char *tname = elsa_procrustes_type_name(type);
    char pname[64];
    snprintf(pname, sizeof pname, "%s Procrustes", tname);
    if (by.n) {
        const double *mats[2] = {A, B};
        const char *ids[2] = {"edge", "procrustes"};
        const char *labels[2] = {scale ? "edge lengths (scale-normalised)" : "edge lengths",
                                 pname};
        if ((code = sc_retrieval_score(cmd, ctx, &ret, 2, mats, ids, labels)))
            goto done;
    }
    if ((eout && write_matrix(ctx, eout, n, names, A)) ||
        (pout && write_matrix(ctx, pout, n, names, B)) ||
        (by.output && sc_retrieval_csv(ctx, by.output, &ret))) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    if (json && !quiet) {
        printf("{\"store\": ");
        cli_json_string(stdout, path);
        printf(", \"where\": ");
        cli_json_string(stdout, sel->where);
        printf(", \"rows\": %lld, \"pairs\": %lld, \"edge\": \"%s\", \"procrustes\": \"%s\", "
               "\"reflect\": %s, \"pearson\": %.9g, \"spearman\": %.9g, \"mantel\": {\"on\": "
               "\"%s\", \"r\": %.9g, \"p\": %.9g, \"permutations\": %ld, \"seed\": %ld}, "
               "\"nearest_agreement\": %.9g, \"nearest_same\": %lld, \"seconds\": {\"edge\": "
               "%.4f, \"procrustes\": %.4f, \"total\": %.4f}",
               (long long)n, (long long)cr.pairs, scale ? "scale-normalised" : "raw", tname,
               reflect ? "true" : "false", cr.pearson, cr.spearman, pearson ? "values" : "ranks",
               cr.mantel_r, cr.mantel_p, perms, seed, cr.nearest_agreement,
               (long long)cr.nearest_same, t_edge, t_proc, elsa_now() - t0);
        if (by.n) {
            printf(", \"retrieval\": ");
            sc_retrieval_json(stdout, &ret);
        }
        printf("}\n");
    } else if (!quiet) {
        printf("%lld rows%s%s%s: %s edge-length distances vs %s Procrustes distances%s\n",
               (long long)n, sel->where[0] ? " (" : "", sel->where, sel->where[0] ? ")" : "",
               scale ? "scale-normalised" : "raw", tname, reflect ? " (reflections allowed)" : "");
        printf("  pearson %.4f  spearman %.4f over %lld pairs\n", cr.pearson, cr.spearman,
               (long long)cr.pairs);
        printf("  mantel (%s): r %.4f, p %.4g from %ld permutations (seed %ld)\n",
               pearson ? "values" : "ranks", cr.mantel_r, cr.mantel_p, perms, seed);
        printf("  nearest neighbour agreement: %lld of %lld rows (%.1f%%)\n",
               (long long)cr.nearest_same, (long long)n, 100 * cr.nearest_agreement);
        if (by.n)
            sc_retrieval_print(stdout, &ret);
        printf("  time: edge lengths %.2fs, procrustes %.2fs\n", t_edge, t_proc);
    }
done:
    sc_retrieval_free(&ret);
    if (names)
        for (int64_t i = 0; i < n; i++)
            free(names[i]);
    free(names);
    free(A);
    free(B);
    free(X);
    elsa_procrustes_set_free(&ps);
    elsa_stats_data_free(&d);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return code;
}
