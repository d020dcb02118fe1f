/* elsa project, elsa walk: using a stored PCA model (elsa pca). */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_stats.h"

/* The model named name (or the default for the selection) from the store;
 * computed in memory (not stored) when absent, and *computed set (the
 * caller says so on stderr when it succeeds: a failure is one line). */
static int load_model(const char *cmd, elsa_context *ctx, const elsa_store *s, const char *name,
                      const sc_where *where, int scale_normalise, int32_t modes,
                      int *computed, elsa_stats_pca **p, char *used, size_t used_size)
{
    elsa_stats_selection *sel = NULL;
    int rc = elsa_stats_selection_alloc(ctx, s, where->n, where->cond, &sel);
    if (rc)
        return elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                   : cli_fail(cmd, ctx);
    if (name)
        snprintf(used, used_size, "%s", name);
    else
        elsa_stats_result_name(scale_normalise ? "pca-scaled" : "pca", sel, used, used_size);
    char path[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX + 16];
    snprintf(path, sizeof path, "/results/%s", used);
    if (elsa_store_path_kind(s, path) == 1 || name) {
        elsa_stats_selection_free(&sel);
        if (elsa_stats_pca_read(ctx, s, used, p))
            return cli_fail(cmd, ctx);
        if (modes > (*p)->k) {
            int32_t k = (*p)->k;
            elsa_stats_pca_free(p);
            return cli_usage_error(cmd, "--modes %d: /results/%s has %d mode%s", modes, used, k,
                                   k == 1 ? "" : "s");
        }
        return CLI_OK;
    }
    *computed = 1;
    elsa_stats_pca_options o = elsa_stats_pca_options_default();
    o.data.scale_normalise = scale_normalise;
    rc = elsa_stats_pca_run(ctx, s, sel, &o, p);
    elsa_stats_selection_free(&sel);
    if (rc)
        return elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error(cmd, "%s", elsa_context_message(ctx))
                   : cli_fail(cmd, ctx);
    if (modes > (*p)->k) {
        int32_t k = (*p)->k;
        elsa_stats_pca_free(p);
        return cli_usage_error(cmd, "--modes %d: the data have %d mode%s of non-zero variance",
                               modes, k, k == 1 ? "" : "s");
    }
    return CLI_OK;
}

/* ---- elsa project --------------------------------------------------------- */

static const char *project_help =
    "usage: elsa project STORE [--modes K] [-o SCORES.csv] [MESH...] [--quality]\n\n"
    "Scores of every row of the store (and of any MESH files given, which must\n"
    "have the store's connectivity) on the first K modes of the PCA model\n"
    "/results/pca[-scaled][-WHERE] (computed on the fly, not stored, when\n"
    "absent), with the rows' labels: ready for a scatter plot (the paper's\n"
    "Fig. 9; 'elsa plot scatter').  CSV columns: name, every label, in_model\n"
    "(1 when the row was used to fit the model), s1..sK, residual (what the K\n"
    "modes leave out).\n"
    "--quality reports the model-quality measures for k = 1..K: compactness\n"
    "(cumulative variance); generalisation, by leave-one-out: each of the\n"
    "model's n rows in turn left out, a k-mode model fitted to the other n - 1,\n"
    "the row projected on it and reconstructed; the mean (and sd) over the n\n"
    "rows of the distance to its reconstruction, computed from the Gram matrix\n"
    "without refitting; specificity (mean distance of seeded random model\n"
    "samples to the nearest training row).  Distances are Euclidean in the\n"
    "model's space.  Only the model's rows take part: to test on rows held out\n"
    "by label, fit the model with --except (elsa pca STORE --except subject=S)\n"
    "and read their scores and residual here (in_model 0).\n\n"
    "options:\n"
    "  -k, --modes K          modes (default 3, at most the model's)\n"
    "  -o, --output FILE      the scores CSV (default stdout; \"-\" stdout)\n"
    "      --pca NAME         the model /results/NAME\n"
    "  -w, --where KEY=VALUE  the default model's selection (repeatable)\n"
    "      --except KEY=VALUE the default model leaves these rows out (repeatable)\n"
    "  -s, --scale-normalise  the scale-normalised model (pca-scaled...)\n"
    "      --quality          compactness, generalisation, specificity\n"
    "      --quality-output FILE  them as CSV: k,compactness,generalisation,\n"
    "                         generalisation_sd,specificity,specificity_sd\n"
    "      --samples N        specificity samples (default 1000)\n"
    "      --seed S           specificity seed (default 1)\n"
    "      --json             the quality summary as JSON on stdout\n"
    "      --embed PATTERN    also realise each MESH's projection (the model's\n"
    "                         reconstruction on K modes) as a mesh: a pattern\n"
    "                         with one integer conversion (proj_%d.obj), or a\n"
    "                         file for one MESH; embedded as a statistical target\n"
    "                         of the model's rows (embed/target.h) with its quality\n"
    "                         (edge errors, outside, self-intersections) reported:\n"
    "                         a held-out mesh's leave-one-out generalisation as a\n"
    "                         shape\n"
    "  -t, --triangulate      split polygons of the MESH files into fans\n"
    "      --progress         a line per step on stderr with the elapsed time\n"
    "                         (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet            no summary, no progress\n"
    "  -h, --help             this text\n\n"
    "Every row and MESH is read and checked before the first line is written\n"
    "(stdout included): a bad MESH leaves no partial table.\n\n"
    "exit status: 0 ok, 1 usage (K larger than the model), 2 bad input (not a\n"
    "store, a mesh of another connectivity, no such model), 3 an embedded\n"
    "projection is not usable (the mesh is written), 4 I/O failure.\n";

/* The scores CSV of elsa project, held in memory until every input is read:
 * one line per store row, then one per mesh file. */
typedef struct score_table {
    int64_t n, cap;      /* lines */
    int32_t k;           /* score columns */
    int64_t n_keys;      /* label columns */
    char **keys;         /* n_keys label keys */
    char **name;         /* n */
    char **label;        /* n x n_keys ("" for mesh files) */
    uint8_t *in_model;   /* n */
    double *score;       /* n x k */
    double *residual;    /* n */
} score_table;

static void score_table_free(score_table *t)
{
    for (int64_t i = 0; i < t->n; i++) {
        free(t->name[i]);
        for (int64_t j = 0; j < t->n_keys; j++)
            free(t->label[i * t->n_keys + j]);
    }
    for (int64_t j = 0; j < t->n_keys; j++)
        free(t->keys ? t->keys[j] : NULL);
    free(t->keys);
    free(t->name);
    free(t->label);
    free(t->in_model);
    free(t->score);
    free(t->residual);
    memset(t, 0, sizeof *t);
}

/* Room for cap lines; -1 when out of memory. */
static int score_table_reserve(score_table *t, int64_t cap)
{
    t->cap = cap;
    t->name = calloc((size_t)cap, sizeof *t->name);
    t->label = calloc((size_t)(cap * t->n_keys + 1), sizeof *t->label);
    t->in_model = calloc((size_t)cap, 1);
    t->score = calloc((size_t)(cap * t->k + 1), sizeof *t->score);
    t->residual = calloc((size_t)cap, sizeof *t->residual);
    return t->name && t->label && t->in_model && t->score && t->residual ? 0 : -1;
}

static char *copy_text(const char *text)
{
    char *c = malloc(strlen(text) + 1);
    if (c)
        strcpy(c, text);
    return c;
}

/* Adds a line for the length vector L named name (labels NULL: empty). */
static int score_table_add(score_table *t, const elsa_stats_pca *p, const double *L,
                           const char *name, char *const *labels, int in_model)
{
    int64_t i = t->n;
    t->name[i] = copy_text(name);
    if (!t->name[i])
        return -1;
    t->n++;
    for (int64_t j = 0; j < t->n_keys; j++)
        if (!(t->label[i * t->n_keys + j] = copy_text(labels ? labels[j] : "")))
            return -1;
    t->in_model[i] = (uint8_t)in_model;
    elsa_stats_pca_project(p, L, t->k, t->score + i * t->k, &t->residual[i]);
    return 0;
}

static void score_table_write(FILE *f, const score_table *t)
{
    fputs("name", f);
    for (int64_t j = 0; j < t->n_keys; j++) {
        fputc(',', f);
        cli_csv_field(f, t->keys[j]);
    }
    fputs(",in_model", f);
    for (int32_t j = 0; j < t->k; j++)
        fprintf(f, ",s%d", j + 1);
    fputs(",residual\n", f);
    for (int64_t i = 0; i < t->n; i++) {
        cli_csv_field(f, t->name[i]);
        for (int64_t j = 0; j < t->n_keys; j++) {
            fputc(',', f);
            cli_csv_field(f, t->label[i * t->n_keys + j]);
        }
        fprintf(f, ",%d", t->in_model[i]);
        for (int32_t j = 0; j < t->k; j++)
            fprintf(f, ",%.17g", t->score[i * t->k + j]);
        fprintf(f, ",%.17g\n", t->residual[i]);
    }
}

/* The scores of every store row and of every mesh file on the first k modes
 * of p, into t; the meshes must have the store's connectivity.  Returns the
 * exit code (CLI_OK). */
static int score_rows(const char *cmd, elsa_context *ctx, const elsa_store *s,
                      const elsa_stats_pca *p, int32_t k, char **meshes, int n_meshes,
                      const elsa_read_options *ro, score_table *t)
{
    const int64_t N = elsa_store_N(s);
    const elsa_topology *topo = elsa_store_topology(s);
    t->k = k;
    if (elsa_store_child_count(ctx, s, "/shapes/labels", &t->n_keys))
        return cli_fail(cmd, ctx);
    t->keys = calloc((size_t)t->n_keys + 1, sizeof *t->keys);
    uint8_t *in_model = calloc((size_t)N, 1);
    double *L = malloc(sizeof(double) * (size_t)p->E);
    char **labels = calloc((size_t)t->n_keys + 1, sizeof *labels);
    int code = t->keys && in_model && L && labels &&
                       !score_table_reserve(t, N + n_meshes)
                   ? CLI_OK
                   : cli_error(cmd, CLI_IO, "out of memory");
    for (int64_t j = 0; j < t->n_keys && !code; j++) {
        t->keys[j] = malloc(ELSA_STORE_STRING_MAX);
        labels[j] = malloc(ELSA_STORE_STRING_MAX);
        if (!t->keys[j] || !labels[j])
            code = cli_error(cmd, CLI_IO, "out of memory");
        else if (elsa_store_child_name(ctx, s, "/shapes/labels", j, t->keys[j],
                                       ELSA_STORE_STRING_MAX))
            code = cli_fail(cmd, ctx);
    }
    for (int64_t i = 0; i < p->n && !code; i++)
        in_model[p->rows[i]] = 1;
    char name[ELSA_STORE_STRING_MAX];
    for (int64_t i = 0; i < N && !code; i++) {
        int rc = elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, i, L);
        if (!rc)
            rc = elsa_store_row_name(ctx, s, i, name, sizeof name);
        for (int64_t j = 0; j < t->n_keys && !rc; j++)
            rc = elsa_store_label_get(ctx, s, t->keys[j], i, labels[j], ELSA_STORE_STRING_MAX);
        if (rc)
            code = cli_fail(cmd, ctx);
        else if (score_table_add(t, p, L, name, labels, in_model[i]))
            code = cli_error(cmd, CLI_IO, "out of memory");
    }
    elsa_mesh_set *set = NULL;
    if (!code && n_meshes > 0 &&
        elsa_mesh_set_read(ctx, n_meshes, (const char *const *)meshes, ro, topo, "the store",
                           &set))
        code = cli_fail(cmd, ctx);
    for (int f = 0; set && f < set->K && !code; f++) {
        elsa_mesh_edge_lengths(topo, set->X[f], L);
        if (score_table_add(t, p, L, meshes[f], NULL, 0))
            code = cli_error(cmd, CLI_IO, "out of memory");
    }
    elsa_mesh_set_free(&set);
    for (int64_t j = 0; labels && j < t->n_keys; j++)
        free(labels[j]);
    free(labels);
    free(L);
    free(in_model);
    return code;
}

/* The model-quality measures for k = 1..K (stats/quality.h). */
typedef struct model_quality {
    double *gm, *gs, *sm, *ss; /* K each: generalisation and specificity, mean and sd */
    double seconds_generalisation;
} model_quality;

static void model_quality_free(model_quality *q)
{
    free(q->gm);
    free(q->gs);
    free(q->sm);
    free(q->ss);
    memset(q, 0, sizeof *q);
}

/* Generalisation (NaN for k > n - 2 or without a Gram matrix) and
 * specificity; returns the exit code. */
static int quality_compute(const char *cmd, elsa_context *ctx, const elsa_stats_pca *p,
                           int32_t k, long samples, uint64_t seed, model_quality *q)
{
    int32_t kg = k < p->n - 2 ? k : (int32_t)(p->n - 2);
    q->gm = calloc((size_t)k, sizeof *q->gm);
    q->gs = calloc((size_t)k, sizeof *q->gs);
    q->sm = calloc((size_t)k, sizeof *q->sm);
    q->ss = calloc((size_t)k, sizeof *q->ss);
    if (!q->gm || !q->gs || !q->sm || !q->ss)
        return cli_error(cmd, CLI_IO, "out of memory");
    double t0 = elsa_now();
    if (kg >= 1 && p->gram && elsa_stats_generalisation(ctx, p, kg, q->gm, q->gs))
        return cli_fail(cmd, ctx);
    for (int32_t j = p->gram && kg > 0 ? kg : 0; j < k; j++)
        q->gm[j] = q->gs[j] = NAN;
    q->seconds_generalisation = elsa_now() - t0;
    if (elsa_stats_specificity(ctx, p, k, samples, seed, q->sm, q->ss))
        return cli_fail(cmd, ctx);
    return CLI_OK;
}

static void quality_print(FILE *f, int json, const char *used, const elsa_stats_pca *p,
                          int32_t k, const model_quality *q, long samples, long seed)
{
    if (json) {
        fprintf(f, "{\"model\": ");
        cli_json_string(f, used);
        fprintf(f, ", \"rows\": %lld, \"modes\": %d, \"samples\": %ld, \"seed\": %ld, "
                "\"quality\": [", (long long)p->n, k, samples, seed);
        for (int32_t j = 0; j < k; j++) {
            fprintf(f, "%s{\"k\": %d, \"compactness\": %.9g, ", j ? ", " : "", j + 1,
                    p->cumulative[j]);
            if (isnan(q->gm[j]))
                fprintf(f, "\"generalisation\": null, ");
            else
                fprintf(f, "\"generalisation\": %.9g, \"generalisation_sd\": %.9g, ", q->gm[j],
                        q->gs[j]);
            fprintf(f, "\"specificity\": %.9g, \"specificity_sd\": %.9g}", q->sm[j], q->ss[j]);
        }
        fprintf(f, "], \"seconds_generalisation\": %.4f}\n", q->seconds_generalisation);
        return;
    }
    fprintf(f, "model /results/%s: %lld rows, %d mode%s%s\n", used, (long long)p->n, p->k,
            p->k == 1 ? "" : "s",
            p->scale_normalise ? " (scale-normalised)" : "");
    fprintf(f, "     k  compactness  generalisation (sd)        specificity (sd)\n");
    for (int32_t j = 0; j < k; j++)
        fprintf(f, "  %4d  %10.4f%%  %-12.6g (%-10.4g)  %-12.6g (%.4g)\n", j + 1,
                100 * p->cumulative[j], q->gm[j], q->gs[j], q->sm[j], q->ss[j]);
    fprintf(f, "  (leave-one-out over %lld rows in %.2fs; specificity from %ld sample%s, "
            "seed %ld)\n", (long long)p->n, q->seconds_generalisation, samples,
            samples == 1 ? "" : "s", seed);
}

/* Realises the projection of each mesh file (K modes of p) as a target of
 * the model's rows, written by the pattern; reports on f (NULL: none).  Returns the exit
 * code (CLI_NUMERIC when one is not usable). */
static int embed_projections(const char *cmd, elsa_context *ctx, const elsa_store *s,
                             const elsa_stats_pca *p, int32_t k, char **meshes, int n_meshes,
                             const elsa_read_options *ro, const char *pattern, FILE *f)
{
    const elsa_topology *t = elsa_store_topology(s);
    elsa_stats_selection rows = {.n = p->n, .rows = p->rows};
    sc_embedding em;
    sc_embedding_init(&em);
    em.store = s;
    elsa_stats_examples *ex = NULL;
    elsa_mesh_set *set = NULL;
    elsa_mesh *ref = NULL;
    double *L = malloc(sizeof(double) * t->E), *beta = malloc(sizeof(double) * t->E);
    double *c = malloc(sizeof(double) * (size_t)k);
    int code = L && beta && c ? CLI_OK : cli_error(cmd, CLI_IO, "out of memory"), poor = 0;
    if (!code && (elsa_stats_examples_alloc(ctx, s, &rows, 0, 1, &ex) ||
                  elsa_embedder_alloc(ctx, t, NULL, &em.emb)))
        code = cli_fail(cmd, ctx);
    em.examples = ex;
    if (!code && elsa_mesh_set_read(ctx, n_meshes, (const char *const *)meshes, ro, t,
                                    "the store", &set))
        code = cli_fail(cmd, ctx);
    for (int i = 0; !code && i < n_meshes; i++) {
        char name[4200], note[900], what[4300];
        cli_pattern_name(name, sizeof name, pattern, i);
        snprintf(what, sizeof what, "the projection of %s", meshes[i]);
        elsa_embed_result r;
        elsa_mesh_edge_lengths(t, set->X[i], L);
        elsa_stats_pca_project(p, L, k, c, NULL);
        elsa_stats_pca_shape(p, k, c, L, p->bending_mean ? beta : NULL);
        /* the reference: the row nearest the projection */
        elsa_embed_target near;
        if (elsa_stats_examples_target(ctx, ex, s, L, NULL, NULL, &near) ||
            sc_fix_lengths(ctx, t, NULL, ex, L, SC_FIX_CLAMP, what, note, sizeof note) ||
            elsa_store_row_mesh(ctx, s, ex->near[0], &ref) ||
            sc_embed_write(ctx, &em, t, L, p->bending_mean ? beta : NULL, ref->X, name, &r)) {
            code = cli_fail(cmd, ctx);
            break;
        }
        if (note[0])
            fprintf(stderr, "elsa project: %s: %s\n", what, note);
        char label[8500];
        snprintf(label, sizeof label, "%s -> %s", meshes[i], name);
        if (f)
            sc_print_quality(f, label, &r);
        if (cli_embed_failed(&r)) {
            char why[256];
            cli_embed_failure(&r, why, sizeof why);
            fprintf(stderr, "elsa project: %s %s; written anyway\n", name, why);
            poor++;
        }
        elsa_mesh_free(&ref);
    }
    elsa_mesh_set_free(&set);
    elsa_mesh_free(&ref);
    elsa_embedder_free(&em.emb);
    elsa_stats_examples_free(&ex);
    free(L);
    free(beta);
    free(c);
    return code ? code : poor ? CLI_NUMERIC : CLI_OK;
}

int elsa_cmd_project(int argc, char **argv)
{
    const char *cmd = "project";
    static const struct option longopts[] = {
        {"modes", required_argument, NULL, 'k'}, {"output", required_argument, NULL, 'o'},
        {"pca", required_argument, NULL, 'P'}, {"where", required_argument, NULL, 'w'},
        {"except", required_argument, NULL, SC_OPT_EXCEPT},
        {"scale-normalise", no_argument, NULL, 's'}, {"scale-normalize", no_argument, NULL, 's'},
        {"quality", no_argument, NULL, 'Q'}, {"quality-output", required_argument, NULL, 'R'},
        {"samples", required_argument, NULL, 'n'}, {"seed", required_argument, NULL, 'S'},
        {"json", no_argument, NULL, 'j'}, {"triangulate", no_argument, NULL, 't'},
        {"quiet", no_argument, NULL, 'q'}, {"help", no_argument, NULL, 'h'},
        {"embed", required_argument, NULL, 'E'}, {NULL, 0, NULL, 0}};
    sc_where where = {0};
    const char *output = NULL, *pca_name = NULL, *qout = NULL, *embed = NULL;
    int sn = 0, quality = 0, json = 0, quiet = 0, c;
    long modes = 3, samples = 1000, seed = 1;
    int modes_given = 0;
    elsa_read_options ro = elsa_read_options_default();
    optind = 1;
    while ((c = cli_getopt(argc, argv, "k:o:w:stqh", longopts)) != -1) {
        switch (c) {
        case 'k':
            if (sc_parse_int(optarg, 1, &modes))
                return cli_usage_error(cmd, "--modes '%s': need a whole number "
                                       "in 1..1000000000", optarg);
            modes_given = 1;
            break;
        case 'o': output = optarg; break;
        case 'P': pca_name = optarg; break;
        case 'w':
        case SC_OPT_EXCEPT:
            if (sc_add_where(cmd, &where, optarg, c == SC_OPT_EXCEPT))
                return CLI_USAGE;
            break;
        case 's': sn = 1; break;
        case 'Q': quality = 1; break;
        case 'R': qout = optarg; quality = 1; break;
        case 'n':
            if (sc_parse_int(optarg, 1, &samples))
                return cli_usage_error(cmd, "--samples '%s': need a whole number "
                                       "in 1..1000000000", optarg);
            break;
        case 'S':
            if (sc_parse_int(optarg, 0, &seed))
                return cli_usage_error(cmd, "--seed '%s': need a whole number "
                                       "in 0..1000000000", optarg);
            break;
        case 'j': json = 1; break;
        case 't': ro.triangulate = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(project_help, stdout); return CLI_OK;
        case 'E': embed = optarg; break;
        default: return cli_unknown_option(cmd);
        }
    }
    if (argc - optind < 1)
        return cli_usage_error(cmd, "no store given");
    const char *path = argv[optind];
    char **meshes = argv + optind + 1;
    const int n_meshes = argc - optind - 1;
    if (embed) {
        int pk = cli_pattern_kind(embed);
        char first[4200];
        if (!n_meshes)
            return cli_usage_error(cmd, "--embed realises the projections of MESH files: give "
                                   "some");
        if (pk < 0 || (pk == 0 && n_meshes > 1))
            return cli_usage_error(cmd, pk < 0 ? "--embed '%s': a pattern needs exactly one "
                                   "integer conversion such as %%d" : "--embed '%s': %d meshes "
                                   "need a pattern such as proj_%%d.obj", embed, n_meshes);
        cli_pattern_name(first, sizeof first, embed, 0);
        if (!elsa_mesh_file_supported(first))
            return cli_usage_error(cmd, "--embed '%s': unknown mesh format (use .obj, .off, .ply "
                                   "or .stl)", embed);
    }
    {
        /* --embed's pattern stands for one name per MESH */
        const char *outs[3] = {output, qout, embed};
        int checked = cli_check_files(cmd, (const char *const *)argv + optind, argc - optind,
                                      outs, 3, embed ? n_meshes : 0);
        if (checked)
            return checked;
    }
    if (!output && quality && !n_meshes)
        output = NULL; /* quality only */
    else if (!output)
        output = "-";
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    elsa_stats_pca *p = NULL;
    score_table tab;
    memset(&tab, 0, sizeof tab);
    model_quality q;
    memset(&q, 0, sizeof q);
    cli_out out = {0}, qo = {0};
    char used[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
    int code = CLI_OK, computed = 0;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    code = load_model(cmd, ctx, s, pca_name, &where, sn,
                      modes_given ? (int32_t)modes : 0, &computed, &p, used, sizeof used);
    if (code)
        goto done;
    if (!modes_given && modes > p->k)
        modes = p->k;
    const int32_t k = (int32_t)modes;
    /* every input read and every number computed before the first output */
    cli_progress prog;
    cli_progress_start(&prog, cmd, 2, quiet);
    if (output)
        cli_progress_note(&prog, 0, "scores of %lld row%s and %d file%s",
                          (long long)elsa_store_N(s), elsa_store_N(s) == 1 ? "" : "s", n_meshes,
                          n_meshes == 1 ? "" : "s");
    if (output && (code = score_rows(cmd, ctx, s, p, k, meshes, n_meshes, &ro, &tab)))
        goto done;
    if (quality)
        cli_progress_note(&prog, 1, "compactness, generalisation (leave-one-out), specificity");
    if (quality && (code = quality_compute(cmd, ctx, p, k, samples, (uint64_t)seed, &q)))
        goto done;
    cli_progress_step(&prog, 2);
    cli_progress_end(&prog);
    if (output) {
        if (cli_out_open(ctx, output, &out)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        score_table_write(out.f, &tab);
        if (cli_out_commit(ctx, &out)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    if (quality && qout) {
        if (cli_out_open(ctx, qout, &qo)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        fputs("k,compactness,generalisation,generalisation_sd,specificity,specificity_sd\n", qo.f);
        for (int32_t j = 0; j < k; j++)
            fprintf(qo.f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", j + 1, p->cumulative[j], q.gm[j],
                    q.gs[j], q.sm[j], q.ss[j]);
        if (cli_out_commit(ctx, &qo)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    if (quality && !quiet)
        quality_print(output && !strcmp(output, "-") ? stderr : stdout, json, used, p, k, &q,
                      samples, seed);
    if (embed) {
        cli_progress_start(&prog, cmd, 1, quiet);
        cli_progress_note(&prog, 0, "embedding %d projection%s", n_meshes,
                          n_meshes == 1 ? "" : "s");
        code = embed_projections(cmd, ctx, s, p, k, meshes, n_meshes, &ro, embed,
                                 quiet ? NULL : output && !strcmp(output, "-") ? stderr : stdout);
        cli_progress_step(&prog, 1);
        cli_progress_end(&prog);
    }
done:
    if (computed && !code && !quiet)
        fprintf(stderr, "elsa %s: no stored /results/%s; the PCA was computed for this run "
                "(not stored: run 'elsa pca' to keep it)\n", cmd, used);
    cli_out_abort(&out);
    cli_out_abort(&qo);
    score_table_free(&tab);
    model_quality_free(&q);
    elsa_stats_pca_free(&p);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return code;
}

/* ---- elsa walk ----------------------------------------------------------------- */

static const char *walk_help =
    "usage: elsa walk STORE --mode I --sigmas FROM:TO:COUNT -o WALK_%d.obj\n"
    "       elsa walk STORE --coeffs \"I:C,J:C,...\" -o SHAPE.obj\n\n"
    "Shapes along the principal modes of the PCA model /results/pca[-scaled]\n"
    "[-WHERE] (computed on the fly, not stored, when absent): mean + s sqrt(var_I)\n"
    "mode_I for every s of --sigmas (in standard deviations), or one shape with\n"
    "several modes at once (--coeffs, modes numbered from 1, coefficients in\n"
    "standard deviations).  Each is embedded by one embedder (the topology\n"
    "analysed once) as a statistical target of the model's rows (embed/target.h):\n"
    "started from the rows nearest in length space or the model's regression of\n"
    "the bending angles on the scores, whichever comes nearer to closing, and\n"
    "where the lengths cannot be met an elastic-shell compromise bent toward the\n"
    "regression's angles; the reference is the training row nearest the mean.\n"
    "A scale-normalised model gives shapes of the average size.  Quality is\n"
    "reported per mesh: edge errors, 'outside' (the fraction of interior edges\n"
    "bent outside the rows' range, widened by --outside-margin) and the\n"
    "self-intersecting face pairs (against the most any row has).\n"
    "Lengths that leave the valid set (a length <= 0, a violated triangle\n"
    "inequality) are refused with how far outside they are, unless --clamp\n"
    "(lengths <= 0 raised to the rows' shortest, then the faces clamped) or\n"
    "--shrink; every shape is checked before anything is written.\n\n"
    "options:\n"
    "  -m, --mode I           the mode (1 = largest variance)\n"
    "      --sigmas A:B:N     N values from A to B standard deviations (default\n"
    "                         -3:3:7)\n"
    "      --coeffs LIST      I:C pairs, comma-separated\n"
    "  -o, --output PATTERN   meshes: a pattern with one %d or %0Nd, N 1..9\n"
    "                         (walk_%d.obj: 0, 1, ...) or, for --coeffs, a file\n"
    "      --pca NAME         the model /results/NAME\n"
    "  -w, --where KEY=VALUE  the default model's selection (repeatable)\n"
    "      --except KEY=VALUE the default model leaves these rows out (repeatable)\n"
    "  -s, --scale-normalise  the scale-normalised model\n"
    "      --clamp            shorten the longest sides of bad faces to just inside\n"
    "      --shrink           halve the step from the mean until valid\n"
    "      --report FILE.csv  one line per mesh: index, sigma, file, usable, quality,\n"
    "                         outside, self-intersections, what was fixed\n"
    "      --strict           do not write meshes that are not usable\n"
    SC_EMBEDDING_HELP
    "                         (--report-faces takes a pattern like -o)\n"
    "      --json             the summary as JSON on stdout\n"
    "      --progress         a line per step on stderr with the elapsed time\n"
    "                         (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet            no report, no progress\n"
    "  -h, --help             this text\n\n"
    "exit status: 0 ok, 1 usage (bad --sigmas or --coeffs, mode out of range), 2\n"
    "bad input (not a store, no model, lengths outside the valid set), 3 an\n"
    "embedding is not usable (did not converge, an edge off by more than 50%,\n"
    "more than --outside-max of its edges outside the rows' range, or more\n"
    "self-intersections than any row; written unless --strict), 4 I/O failure.\n";

/* Parses "i:c,j:c" into mode indices (1-based) and coefficients. */
static int parse_coeffs(const char *text, int *n, int32_t **modes, double **coef)
{
    int cnt = 1;
    for (const char *q = text; *q; q++)
        cnt += *q == ',';
    *modes = malloc(sizeof(int32_t) * (size_t)cnt);
    *coef = malloc(sizeof(double) * (size_t)cnt);
    if (!*modes || !*coef)
        return -1;
    const char *q = text;
    for (int i = 0; i < cnt; i++) {
        char *end;
        long m = strtol(q, &end, 10);
        if (end == q || *end != ':' || m < 1 || m > 1000000)
            return -1;
        q = end + 1;
        double v = strtod(q, &end);
        if (end == q || (*end != ',' && *end) || !isfinite(v))
            return -1;
        for (int j = 0; j < i; j++)
            if ((*modes)[j] == (int32_t)m)
                return -1; /* a mode given twice: which value was meant? */
        (*modes)[i] = (int32_t)m;
        (*coef)[i] = v;
        q = end + (*end == ',');
    }
    *n = cnt;
    return 0;
}

int elsa_cmd_walk(int argc, char **argv)
{
    const char *cmd = "walk";
    static const struct option longopts[] = {
        {"mode", required_argument, NULL, 'm'}, {"sigmas", required_argument, NULL, 'S'},
        {"coeffs", required_argument, NULL, 'C'}, {"output", required_argument, NULL, 'o'},
        {"pca", required_argument, NULL, 'P'}, {"where", required_argument, NULL, 'w'},
        {"except", required_argument, NULL, SC_OPT_EXCEPT},
        {"scale-normalise", no_argument, NULL, 's'}, {"scale-normalize", no_argument, NULL, 's'},
        {"clamp", no_argument, NULL, 'c'}, {"shrink", no_argument, NULL, 'r'},
        {"report", required_argument, NULL, 'R'}, {"strict", no_argument, NULL, 'x'},
        {"json", no_argument, NULL, 'j'}, {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'}, SC_EMBEDDING_LONGOPTS, {NULL, 0, NULL, 0}};
    sc_embedding em;
    sc_embedding_init(&em);
    sc_where where = {0};
    const char *output = NULL, *pca_name = NULL, *report = NULL;
    const char *sigmas_text = NULL, *coeffs_text = NULL;
    int sn = 0, fix = SC_FIX_FAIL, strict = 0, json = 0, quiet = 0, c;
    long mode = 0;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "m:o:w:sqh", longopts)) != -1) {
        switch (c) {
        case 'm':
            if (sc_parse_int(optarg, 1, &mode))
                return cli_usage_error(cmd, "--mode '%s': need a mode number >= 1", optarg);
            break;
        case 'S': sigmas_text = optarg; break;
        case 'C': coeffs_text = optarg; break;
        case 'o': output = optarg; break;
        case 'P': pca_name = optarg; break;
        case 'w':
        case SC_OPT_EXCEPT:
            if (sc_add_where(cmd, &where, optarg, c == SC_OPT_EXCEPT))
                return CLI_USAGE;
            break;
        case 's': sn = 1; break;
        case 'c':
        case 'r':
            if (sc_set_fix(cmd, &fix, c == 'c' ? SC_FIX_CLAMP : SC_FIX_SHRINK))
                return CLI_USAGE;
            break;
        case 'R': report = optarg; break;
        case 'x': strict = 1; break;
        case 'j': json = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(walk_help, stdout); return CLI_OK;
        default: {
            int code = sc_embedding_option(cmd, c, optarg, &em);
            if (code)
                return code < 0 ? cli_unknown_option(cmd) : code;
        }
        }
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    if (!output)
        return cli_usage_error(cmd, "no output given (-o WALK_%%d.obj)");
    if (coeffs_text && (mode || sigmas_text))
        return cli_usage_error(cmd, "--coeffs excludes --mode and --sigmas");
    if (!coeffs_text && !mode)
        return cli_usage_error(cmd, "give --mode I (with --sigmas) or --coeffs");
    double *sig = NULL, *coef = NULL;
    int32_t *cmodes = NULL;
    int n_frames = 0, n_coef = 0;
    if (coeffs_text) {
        if (parse_coeffs(coeffs_text, &n_coef, &cmodes, &coef)) {
            free(cmodes);
            free(coef);
            return cli_usage_error(cmd, "--coeffs '%s': need I:C pairs such as \"1:2.0,3:-1.5\", "
                                   "each mode once", coeffs_text);
        }
        n_frames = 1;
    } else {
        n_frames = cli_parse_range(cmd, sigmas_text ? sigmas_text : "-3:3:7", &sig);
        if (n_frames < 0)
            return CLI_USAGE;
        for (int i = 0; i < n_frames; i++)
            if (!isfinite(sig[i])) {
                free(sig);
                return cli_usage_error(cmd, "--sigmas '%s': not finite", sigmas_text);
            }
    }
    int pk = cli_pattern_kind(output);
    char first[4200];
    if (pk < 0 || (pk == 0 && n_frames > 1)) {
        free(sig);
        free(cmodes);
        free(coef);
        return cli_usage_error(cmd, pk < 0 ? "-o '%s': a pattern needs exactly one %%d or "
                               "%%0Nd (N 1..9)" : "-o '%s': %d shapes need a pattern "
                               "such as walk_%%d.obj", output, n_frames);
    }
    cli_pattern_name(first, sizeof first, output, 0);
    const char *faces = em.faces;
    int fk = faces ? cli_pattern_kind(faces) : 0;
    if (faces && (fk < 0 || (fk == 0) != (pk == 0))) {
        free(sig);
        free(cmodes);
        free(coef);
        return cli_usage_error(cmd, "--report-faces '%s': %s", faces, pk == 0
                               ? "one shape, one file (no pattern)"
                               : "a pattern with one integer conversion, as -o has");
    }
    if (!elsa_mesh_file_supported(first)) {
        free(sig);
        free(cmodes);
        free(coef);
        return cli_usage_error(cmd, "-o '%s': unknown mesh format (use .obj, .off, .ply or .stl)",
                               output);
    }
    const char *path = argv[optind];
    {
        const char *outs[3] = {output, report, faces};
        int checked = cli_check_files(cmd, &path, 1, outs, 3, n_frames);
        if (checked) {
            free(sig);
            free(cmodes);
            free(coef);
            return checked;
        }
    }
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    elsa_stats_pca *p = NULL;
    elsa_stats_examples *ex = NULL;
    elsa_mesh *ref = NULL;
    double *Ls = NULL, *betas = NULL, *c_all = NULL, *base = NULL, *beta = NULL, *steps = NULL;
    elsa_embed_result *res = NULL;
    char **notes = NULL;
    cli_out rep = {0};
    char used[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX];
    int code = CLI_OK, computed = 0;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    int32_t need = (int32_t)mode;
    for (int i = 0; i < n_coef; i++)
        need = cmodes[i] > need ? cmodes[i] : need;
    code = load_model(cmd, ctx, s, pca_name, &where, sn, 0, &computed, &p, used,
                      sizeof used);
    if (code)
        goto done;
    if (need > p->k) {
        code = cli_usage_error(cmd, "mode %d: /results/%s has %d mode%s", need, used, p->k,
                               p->k == 1 ? "" : "s");
        goto done;
    }
    const elsa_topology *t = elsa_store_topology(s);
    const int32_t E = t->E, K = p->k;
    {
        elsa_stats_selection rows = {.n = p->n, .rows = p->rows};
        if (elsa_stats_examples_alloc(ctx, s, &rows, 0, 1, &ex)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    Ls = malloc(sizeof(double) * (size_t)E * (size_t)n_frames);
    betas = malloc(sizeof(double) * (size_t)E * (size_t)n_frames);
    c_all = calloc((size_t)K * (size_t)n_frames, sizeof(double));
    base = malloc(sizeof(double) * (size_t)E);
    beta = malloc(sizeof(double) * (size_t)E);
    steps = malloc(sizeof(double) * (size_t)n_frames);
    res = calloc((size_t)n_frames, sizeof *res);
    notes = calloc((size_t)n_frames, sizeof *notes);
    if (!Ls || !betas || !c_all || !base || !beta || !steps || !res || !notes) {
        code = cli_error(cmd, CLI_IO, "out of memory");
        goto done;
    }
    /* every frame's lengths first: refused ones write nothing */
    {
        double *zero = calloc((size_t)K, sizeof(double));
        if (!zero) {
            code = cli_error(cmd, CLI_IO, "out of memory");
            goto done;
        }
        elsa_stats_pca_shape(p, K, zero, base, NULL);
        free(zero);
    }
    for (int i = 0; i < n_frames; i++) {
        double *ci = c_all + (size_t)i * K;
        if (coeffs_text)
            for (int j = 0; j < n_coef; j++)
                ci[cmodes[j] - 1] += coef[j] * sqrt(p->variances[cmodes[j] - 1]);
        else
            ci[mode - 1] = sig[i] * sqrt(p->variances[mode - 1]);
        double *L = Ls + (size_t)i * E;
        elsa_stats_pca_shape(p, K, ci, L, betas + (size_t)i * E);
        char what[128], note[900];
        if (coeffs_text)
            snprintf(what, sizeof what, "--coeffs %s", coeffs_text);
        else
            snprintf(what, sizeof what, "mode %ld at %g sd", mode, sig[i]);
        if (sc_fix_lengths(ctx, t, base, ex, L, fix, what, note, sizeof note)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        steps[i] = 1;
        if (note[0]) {
            notes[i] = strdup(note);
            if (!quiet)
                fprintf(stderr, "elsa walk: %s: %s\n", what, note);
        }
    }
    /* the reference: the training row nearest the mean in score space */
    int64_t best = 0;
    double bd = INFINITY;
    for (int64_t i = 0; i < p->n; i++) {
        double d2 = 0;
        for (int32_t j = 0; j < K; j++)
            d2 += p->scores[i * K + j] * p->scores[i * K + j];
        if (d2 < bd) {
            bd = d2;
            best = i;
        }
    }
    em.strict = strict;
    em.store = s;
    em.examples = ex;
    if (elsa_store_row_mesh(ctx, s, p->rows[best], &ref) ||
        elsa_embedder_alloc(ctx, t, NULL, &em.emb)) {
        code = cli_fail(cmd, ctx);
        goto done;
    }
    if (!p->bending_mean && !quiet)
        fprintf(stderr, "elsa walk: the model has no bending regression; the reference's angles "
                "are the initial guess\n");
    int not_converged = 0, poor = 0, written = 0;
    double worst_max = 0, worst_closure = 0;
    cli_progress prog;
    cli_progress_start(&prog, cmd, n_frames, quiet);
    for (int i = 0; i < n_frames; i++) {
        char name[4200];
        cli_pattern_name(name, sizeof name, output, i);
        cli_progress_note(&prog, i, "embedding %s", name);
        double *bi = p->bending_mean ? betas + (size_t)i * E : NULL;
        char face_name[4200];
        if (faces) {
            cli_pattern_name(face_name, sizeof face_name, faces, i);
            em.faces = face_name;
        }
        if (sc_embed_write(ctx, &em, t, Ls + (size_t)i * E, bi, ref->X, name, &res[i])) {
            code = cli_fail(cmd, ctx);
            elsa_error_prefix(ctx, "%s: ", name);
            goto done;
        }
        not_converged += !res[i].converged;
        poor += res[i].converged && cli_embed_failed(&res[i]);
        written += !cli_embed_failed(&res[i]) || !strict;
        worst_max = res[i].max_rel > worst_max ? res[i].max_rel : worst_max;
        worst_closure = res[i].closure_energy_final > worst_closure ? res[i].closure_energy_final
                                                                    : worst_closure;
        if (!quiet && !json) {
            char label[4300];
            if (coeffs_text)
                snprintf(label, sizeof label, "%s", name);
            else
                snprintf(label, sizeof label, "%s (%+.3g sd)", name, sig[i]);
            sc_print_quality(stdout, label, &res[i]);
        }
    }
    cli_progress_step(&prog, n_frames);
    cli_progress_end(&prog);
    if (report) {
        if (cli_out_open(ctx, report, &rep)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
        fputs("index,sigma,file,usable,converged,closure_energy,rms_rel,max_rel,rms_rel_edge,"
              "outside,self_intersections,example_intersections,compromise,fixed\n", rep.f);
        for (int i = 0; i < n_frames; i++) {
            char name[4200];
            cli_pattern_name(name, sizeof name, output, i);
            fprintf(rep.f, "%d,%.17g,", i, coeffs_text ? NAN : sig[i]);
            cli_csv_field(rep.f, name);
            fprintf(rep.f, ",%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%lld,%lld,%d,",
                    !cli_embed_failed(&res[i]), res[i].converged, res[i].closure_energy_final,
                    res[i].rms_rel, res[i].max_rel, res[i].rms_rel_edge, res[i].outside,
                    (long long)res[i].self_intersections,
                    (long long)res[i].example_intersections, res[i].compromise);
            cli_csv_field(rep.f, notes[i] ? notes[i] : "");
            fputc('\n', rep.f);
        }
        if (cli_out_commit(ctx, &rep)) {
            code = cli_fail(cmd, ctx);
            goto done;
        }
    }
    if (json && !quiet) {
        printf("{\"model\": ");
        cli_json_string(stdout, used);
        printf(", \"mode\": %ld, \"meshes\": [", mode);
        for (int i = 0; i < n_frames; i++) {
            char name[4200];
            cli_pattern_name(name, sizeof name, output, i);
            printf("%s{\"file\": ", i ? ",\n  " : "\n  ");
            cli_json_string(stdout, name);
            if (!coeffs_text)
                printf(", \"sigma\": %.9g", sig[i]);
            printf(", \"fixed\": %s, \"quality\": ", notes[i] ? "true" : "false");
            sc_json_quality(stdout, &res[i]);
            printf("}");
        }
        printf("],\n \"written\": %d, \"not_converged\": %d, \"poor\": %d, \"worst_max_rel\": "
               "%.6g, \"worst_closure_energy\": %.6g}\n", written, not_converged, poor, worst_max,
               worst_closure);
    } else if (!quiet) {
        printf("walk on /results/%s: %d meshes written, worst max_rel %.3g, worst closure "
               "energy %.3g%s\n", used, written, worst_max, worst_closure,
               not_converged + poor ? " (some embeddings failed)" : "");
    }
    if (not_converged + poor) {
        char why[200] = "";
        for (int i = 0; i < n_frames && !why[0]; i++)
            if (cli_embed_failed(&res[i]))
                cli_embed_failure(&res[i], why, sizeof why);
        fprintf(stderr, "elsa walk: %d of %d embeddings failed (the first %s)%s\n",
                not_converged + poor, n_frames, why,
                strict ? "; those meshes were not written (--strict)" : "");
        code = CLI_NUMERIC;
    }
done:
    if (computed && !code && !quiet)
        fprintf(stderr, "elsa %s: no stored /results/%s; the PCA was computed for this run "
                "(not stored: run 'elsa pca' to keep it)\n", cmd, used);
    cli_out_abort(&rep);
    if (notes)
        for (int i = 0; i < n_frames; i++)
            free(notes[i]);
    free(notes);
    free(res);
    free(Ls);
    free(betas);
    free(c_all);
    free(base);
    free(beta);
    free(steps);
    free(sig);
    free(cmodes);
    free(coef);
    elsa_embedder_free(&em.emb);
    elsa_stats_examples_free(&ex);
    elsa_mesh_free(&ref);
    elsa_stats_pca_free(&p);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return code;
}
