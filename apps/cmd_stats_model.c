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
        return sc_fail(cmd, ctx);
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
        return sc_fail(cmd, ctx);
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
                      const elsa_mesh_file_read_options *ro, score_table *t)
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
                             const elsa_mesh_file_read_options *ro, const char *pattern, FILE *f)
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
                  elsa_embed_plan_alloc(ctx, t, NULL, &em.emb)))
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
    elsa_embed_plan_free(&em.emb);
    elsa_stats_examples_free(&ex);
    free(L);
    free(beta);
    free(c);
    return code ? code : poor ? CLI_NUMERIC : CLI_OK;
}

typedef struct project_args {
    sc_where where;
    const char *output, *pca_name, *qout, *embed; /* -o, --pca, --quality-output, --embed */
    int sn, quality, json, quiet, modes_given;
    long modes, samples, seed;
    elsa_mesh_file_read_options ro;
    const char *path; /* the store */
    char **meshes;    /* the MESH operands */
    int n_meshes;
} project_args;

/* One option (c, optarg) into pa: CLI_OK, SC_HELP, or a usage error. */
static int project_option(const char *cmd, int c, const char *arg, project_args *pa)
{
    switch (c) {
    case 'k':
        if (sc_parse_int(arg, 1, &pa->modes))
            return cli_usage_error(cmd, "--modes '%s': need a whole number in 1..1000000000",
                                   arg);
        pa->modes_given = 1;
        return CLI_OK;
    case 'o': pa->output = arg; return CLI_OK;
    case 'P': pa->pca_name = arg; return CLI_OK;
    case 'w':
    case SC_OPT_EXCEPT: return sc_add_where(cmd, &pa->where, arg, c == SC_OPT_EXCEPT);
    case 's': pa->sn = 1; return CLI_OK;
    case 'Q': pa->quality = 1; return CLI_OK;
    case 'R': pa->qout = arg; pa->quality = 1; return CLI_OK;
    case 'n':
        if (sc_parse_int(arg, 1, &pa->samples))
            return cli_usage_error(cmd, "--samples '%s': need a whole number in 1..1000000000",
                                   arg);
        return CLI_OK;
    case 'S':
        if (sc_parse_int(arg, 0, &pa->seed))
            return cli_usage_error(cmd, "--seed '%s': need a whole number in 0..1000000000",
                                   arg);
        return CLI_OK;
    case 'j': pa->json = 1; return CLI_OK;
    case 't': pa->ro.triangulate = 1; return CLI_OK;
    case 'q': pa->quiet = 1; return CLI_OK;
    case 'h': fputs(project_help, stdout); return SC_HELP;
    case 'E': pa->embed = arg; return CLI_OK;
    default: return cli_unknown_option(cmd);
    }
}

/* --embed: meshes to realise, one name per MESH, a mesh format. */
static int project_check_embed(const char *cmd, const project_args *pa)
{
    const char *embed = pa->embed;
    const int n = pa->n_meshes, pk = cli_pattern_kind(embed);
    if (!n)
        return cli_usage_error(cmd, "--embed realises the projections of MESH files: give some");
    if (pk < 0 || (pk == 0 && n > 1))
        return cli_usage_error(cmd, pk < 0 ? "--embed '%s': a pattern needs exactly one "
                               "integer conversion such as %%d" : "--embed '%s': %d meshes "
                               "need a pattern such as proj_%%d.obj", embed, n);
    char first[4200];
    cli_pattern_name(first, sizeof first, embed, 0);
    if (!elsa_mesh_file_supported(first))
        return cli_usage_error(cmd, "--embed '%s': unknown mesh format (use .obj, .off, .ply "
                               "or .stl)", embed);
    return CLI_OK;
}

static int project_parse(int argc, char **argv, project_args *pa)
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
    optind = 1;
    int c;
    while ((c = cli_getopt(argc, argv, "k:o:w:stqh", longopts)) != -1) {
        int code = project_option(cmd, c, optarg, pa);
        if (code)
            return code;
    }
    if (argc - optind < 1)
        return cli_usage_error(cmd, "no store given");
    pa->path = argv[optind];
    pa->meshes = argv + optind + 1;
    pa->n_meshes = argc - optind - 1;
    if (pa->embed && project_check_embed(cmd, pa))
        return CLI_USAGE;
    /* --embed's pattern stands for one name per MESH */
    const char *outs[3] = {pa->output, pa->qout, pa->embed};
    int checked = cli_check_files(cmd, (const char *const *)argv + optind, argc - optind, outs,
                                  3, pa->embed ? pa->n_meshes : 0);
    if (checked)
        return checked;
    if (!pa->output && !(pa->quality && !pa->n_meshes))
        pa->output = "-"; /* the scores, unless only the quality is asked for */
    return CLI_OK;
}

/* What elsa project computes and reports. */
typedef struct project_job {
    elsa_store *s;
    elsa_stats_pca *p;
    int32_t k;       /* modes used */
    int computed;    /* the model was computed for this run */
    score_table tab; /* with output */
    model_quality q; /* with --quality */
    char used[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX]; /* the model's name */
} project_job;

/* Every input read and every number computed before the first output. */
static int project_compute(const char *cmd, elsa_context *ctx, project_args *pa,
                           project_job *j)
{
    if (elsa_store_open(ctx, pa->path, ELSA_STORE_READ, NULL, &j->s))
        return cli_fail(cmd, ctx);
    int code = load_model(cmd, ctx, j->s, pa->pca_name, &pa->where, pa->sn,
                          pa->modes_given ? (int32_t)pa->modes : 0, &j->computed, &j->p, j->used,
                          sizeof j->used);
    if (code)
        return code;
    if (!pa->modes_given && pa->modes > j->p->k)
        pa->modes = j->p->k;
    j->k = (int32_t)pa->modes;
    const int64_t N = elsa_store_N(j->s);
    const int n = pa->n_meshes;
    cli_progress prog;
    cli_progress_start(&prog, cmd, 2, pa->quiet);
    if (pa->output)
        cli_progress_note(&prog, 0, "scores of %lld row%s and %d file%s", (long long)N,
                          N == 1 ? "" : "s", n, n == 1 ? "" : "s");
    if (pa->output &&
        (code = score_rows(cmd, ctx, j->s, j->p, j->k, pa->meshes, n, &pa->ro, &j->tab)))
        return code;
    if (pa->quality)
        cli_progress_note(&prog, 1, "compactness, generalisation (leave-one-out), specificity");
    if (pa->quality &&
        (code = quality_compute(cmd, ctx, j->p, j->k, pa->samples, (uint64_t)pa->seed, &j->q)))
        return code;
    cli_progress_step(&prog, 2);
    cli_progress_end(&prog);
    return CLI_OK;
}

static int project_scores_write(elsa_context *ctx, const char *path, const score_table *tab)
{
    cli_out out = {0};
    int rc = cli_out_open(ctx, path, &out);
    if (!rc) {
        score_table_write(out.f, tab);
        rc = cli_out_commit(ctx, &out);
    }
    cli_out_abort(&out);
    return rc;
}

/* --quality-output: one line per k. */
static int project_quality_write(elsa_context *ctx, const char *path, const project_job *j)
{
    const model_quality *q = &j->q;
    cli_out out = {0};
    int rc = cli_out_open(ctx, path, &out);
    if (!rc) {
        fputs("k,compactness,generalisation,generalisation_sd,specificity,specificity_sd\n",
              out.f);
        for (int32_t m = 0; m < j->k; m++)
            fprintf(out.f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", m + 1, j->p->cumulative[m],
                    q->gm[m], q->gs[m], q->sm[m], q->ss[m]);
        rc = cli_out_commit(ctx, &out);
    }
    cli_out_abort(&out);
    return rc;
}

/* The scores, the quality, the embedded projections; the summaries go to
 * stderr when the scores take stdout. */
static int project_report(const char *cmd, elsa_context *ctx, const project_args *pa,
                          const project_job *j)
{
    FILE *f = pa->output && !strcmp(pa->output, "-") ? stderr : stdout;
    if ((pa->output && project_scores_write(ctx, pa->output, &j->tab)) ||
        (pa->quality && pa->qout && project_quality_write(ctx, pa->qout, j)))
        return cli_fail(cmd, ctx);
    if (pa->quality && !pa->quiet)
        quality_print(f, pa->json, j->used, j->p, j->k, &j->q, pa->samples, pa->seed);
    if (!pa->embed)
        return CLI_OK;
    const int n = pa->n_meshes;
    cli_progress prog;
    cli_progress_start(&prog, cmd, 1, pa->quiet);
    cli_progress_note(&prog, 0, "embedding %d projection%s", n, n == 1 ? "" : "s");
    int code = embed_projections(cmd, ctx, j->s, j->p, j->k, pa->meshes, n, &pa->ro, pa->embed,
                                 pa->quiet ? NULL : f);
    cli_progress_step(&prog, 1);
    cli_progress_end(&prog);
    return code;
}

/* Says on stderr that the model used was not stored. */
static void model_computed_note(const char *cmd, const char *used)
{
    fprintf(stderr, "elsa %s: no stored /results/%s; the PCA was computed for this run (not "
            "stored: run 'elsa pca' to keep it)\n", cmd, used);
}

int elsa_cmd_project(int argc, char **argv)
{
    const char *cmd = "project";
    project_args pa = {.modes = 3, .samples = 1000, .seed = 1};
    pa.ro = elsa_mesh_file_read_options_default();
    int code = project_parse(argc, argv, &pa);
    if (code)
        return code == SC_HELP ? CLI_OK : code;
    elsa_context *ctx = elsa_context_alloc();
    project_job j = {0};
    code = project_compute(cmd, ctx, &pa, &j);
    if (!code)
        code = project_report(cmd, ctx, &pa, &j);
    if (j.computed && !code && !pa.quiet)
        model_computed_note(cmd, j.used);
    score_table_free(&j.tab);
    model_quality_free(&j.q);
    elsa_stats_pca_free(&j.p);
    elsa_store_close(&j.s);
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

typedef struct walk_args {
    sc_embedding em;
    sc_where where;
    const char *output, *pca_name, *report; /* -o, --pca, --report */
    const char *faces;                      /* the --report-faces pattern or NULL */
    const char *sigmas_text, *coeffs_text;
    int sn, fix, strict, json, quiet;
    long mode; /* --mode, 0 with --coeffs */
    const char *path;
    /* the shapes: n_frames sigmas of --mode, or one of n_coef --coeffs */
    int n_frames, n_coef;
    double *sig;
    int32_t *cmodes;
    double *coef;
} walk_args;

static void walk_args_free(walk_args *wa)
{
    free(wa->sig);
    free(wa->cmodes);
    free(wa->coef);
}

/* One option (c, optarg) into wa: CLI_OK, SC_HELP, or a usage error. */
static int walk_option(const char *cmd, int c, const char *arg, walk_args *wa)
{
    switch (c) {
    case 'm':
        if (sc_parse_int(arg, 1, &wa->mode))
            return cli_usage_error(cmd, "--mode '%s': need a mode number >= 1", arg);
        return CLI_OK;
    case 'S': wa->sigmas_text = arg; return CLI_OK;
    case 'C': wa->coeffs_text = arg; return CLI_OK;
    case 'o': wa->output = arg; return CLI_OK;
    case 'P': wa->pca_name = arg; return CLI_OK;
    case 'w':
    case SC_OPT_EXCEPT: return sc_add_where(cmd, &wa->where, arg, c == SC_OPT_EXCEPT);
    case 's': wa->sn = 1; return CLI_OK;
    case 'c':
    case 'r': return sc_set_fix(cmd, &wa->fix, c == 'c' ? SC_FIX_CLAMP : SC_FIX_SHRINK)
                         ? CLI_USAGE : CLI_OK;
    case 'R': wa->report = arg; return CLI_OK;
    case 'x': wa->strict = 1; return CLI_OK;
    case 'j': wa->json = 1; return CLI_OK;
    case 'q': wa->quiet = 1; return CLI_OK;
    case 'h': fputs(walk_help, stdout); return SC_HELP;
    default: {
        int code = sc_embedding_option(cmd, c, arg, &wa->em);
        return code < 0 ? cli_unknown_option(cmd) : code;
    }
    }
}

/* The shapes of --coeffs or --sigmas into wa. */
static int walk_frames(const char *cmd, walk_args *wa)
{
    if (wa->coeffs_text) {
        wa->n_frames = 1;
        if (parse_coeffs(wa->coeffs_text, &wa->n_coef, &wa->cmodes, &wa->coef))
            return cli_usage_error(cmd, "--coeffs '%s': need I:C pairs such as \"1:2.0,3:-1.5\", "
                                   "each mode once", wa->coeffs_text);
        return CLI_OK;
    }
    wa->n_frames = cli_parse_range(cmd, wa->sigmas_text ? wa->sigmas_text : "-3:3:7", &wa->sig);
    if (wa->n_frames < 0)
        return CLI_USAGE;
    for (int i = 0; i < wa->n_frames; i++)
        if (!isfinite(wa->sig[i]))
            return cli_usage_error(cmd, "--sigmas '%s': not finite", wa->sigmas_text);
    return CLI_OK;
}

/* -o and --report-faces: a pattern for several shapes, a mesh format; no
 * output over an input. */
static int walk_check_outputs(const char *cmd, walk_args *wa)
{
    const int pk = cli_pattern_kind(wa->output);
    if (pk < 0 || (pk == 0 && wa->n_frames > 1))
        return cli_usage_error(cmd, pk < 0 ? "-o '%s': a pattern needs exactly one %%d or "
                               "%%0Nd (N 1..9)" : "-o '%s': %d shapes need a pattern "
                               "such as walk_%%d.obj", wa->output, wa->n_frames);
    const int fk = wa->faces ? cli_pattern_kind(wa->faces) : 0;
    if (wa->faces && (fk < 0 || (fk == 0) != (pk == 0)))
        return cli_usage_error(cmd, "--report-faces '%s': %s", wa->faces, pk == 0
                               ? "one shape, one file (no pattern)"
                               : "a pattern with one integer conversion, as -o has");
    char first[4200];
    cli_pattern_name(first, sizeof first, wa->output, 0);
    if (!elsa_mesh_file_supported(first))
        return cli_usage_error(cmd, "-o '%s': unknown mesh format (use .obj, .off, .ply or .stl)",
                               wa->output);
    const char *outs[3] = {wa->output, wa->report, wa->faces};
    return cli_check_files(cmd, &wa->path, 1, outs, 3, wa->n_frames);
}

static int walk_parse(int argc, char **argv, walk_args *wa)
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
    optind = 1;
    int c;
    while ((c = cli_getopt(argc, argv, "m:o:w:sqh", longopts)) != -1) {
        int code = walk_option(cmd, c, optarg, wa);
        if (code)
            return code;
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd, argc - optind < 1 ? "no store given" : "one store only");
    wa->path = argv[optind];
    wa->faces = wa->em.faces;
    if (!wa->output)
        return cli_usage_error(cmd, "no output given (-o WALK_%%d.obj)");
    if (wa->coeffs_text && (wa->mode || wa->sigmas_text))
        return cli_usage_error(cmd, "--coeffs excludes --mode and --sigmas");
    if (!wa->coeffs_text && !wa->mode)
        return cli_usage_error(cmd, "give --mode I (with --sigmas) or --coeffs");
    int code = walk_frames(cmd, wa);
    return code ? code : walk_check_outputs(cmd, wa);
}

/* The quality totals of a walk. */
typedef struct walk_tally {
    int not_converged, poor, written; /* poor: converged but not usable */
    double worst_max, worst_closure;  /* the largest max_rel and closure energy */
} walk_tally;

static void walk_tally_add(walk_tally *w, const elsa_embed_result *r, int strict)
{
    const int failed = cli_embed_failed(r);
    w->not_converged += !r->converged;
    w->poor += r->converged && failed;
    w->written += !failed || !strict;
    w->worst_max = r->max_rel > w->worst_max ? r->max_rel : w->worst_max;
    w->worst_closure = r->closure_energy_final > w->worst_closure ? r->closure_energy_final
                                                                  : w->worst_closure;
}

/* What elsa walk computes and reports. */
typedef struct walk_job {
    elsa_store *s;
    elsa_stats_pca *p;
    int computed;           /* the model was computed for this run */
    double *Ls, *betas;     /* n_frames x E: every shape's lengths and bending targets */
    char **notes;           /* n_frames: what was fixed, NULL for nothing */
    elsa_embed_result *res; /* n_frames */
    walk_tally tally;
    char used[ELSA_STORE_STRING_MAX + ELSA_STATS_WHERE_MAX]; /* the model's name */
} walk_job;

static void walk_job_free(walk_job *j, int n_frames)
{
    for (int i = 0; j->notes && i < n_frames; i++)
        free(j->notes[i]);
    free(j->notes);
    free(j->res);
    free(j->Ls);
    free(j->betas);
    elsa_stats_pca_free(&j->p);
    elsa_store_close(&j->s);
}

/* The model, with every mode asked for, and the examples of its rows. */
static int walk_model(const char *cmd, elsa_context *ctx, walk_args *wa, walk_job *j)
{
    if (elsa_store_open(ctx, wa->path, ELSA_STORE_READ, NULL, &j->s))
        return cli_fail(cmd, ctx);
    int32_t need = (int32_t)wa->mode;
    for (int i = 0; i < wa->n_coef; i++)
        need = wa->cmodes[i] > need ? wa->cmodes[i] : need;
    int code = load_model(cmd, ctx, j->s, wa->pca_name, &wa->where, wa->sn, 0, &j->computed,
                          &j->p, j->used, sizeof j->used);
    if (code)
        return code;
    const elsa_stats_pca *p = j->p;
    if (need > p->k)
        return cli_usage_error(cmd, "mode %d: /results/%s has %d mode%s", need, j->used, p->k,
                               p->k == 1 ? "" : "s");
    elsa_stats_selection rows = {.n = p->n, .rows = p->rows};
    if (sc_embedding_open(ctx, &wa->em, j->s, &rows, wa->strict))
        return cli_fail(cmd, ctx);
    return CLI_OK;
}

/* The model coefficients (K) of shape i: --coeffs or sig[i] along --mode,
 * in standard deviations. */
static void walk_coefficients(const walk_args *wa, const elsa_stats_pca *p, int i, double *c)
{
    memset(c, 0, sizeof(double) * (size_t)p->k);
    if (!wa->coeffs_text) {
        c[wa->mode - 1] = wa->sig[i] * sqrt(p->variances[wa->mode - 1]);
        return;
    }
    for (int m = 0; m < wa->n_coef; m++)
        c[wa->cmodes[m] - 1] += wa->coef[m] * sqrt(p->variances[wa->cmodes[m] - 1]);
}

/* "mode 1 at 2 sd" or "--coeffs 1:2": shape i in messages. */
static void walk_shape_name(const walk_args *wa, int i, char *buf, size_t size)
{
    if (wa->coeffs_text)
        snprintf(buf, size, "--coeffs %s", wa->coeffs_text);
    else
        snprintf(buf, size, "mode %ld at %g sd", wa->mode, wa->sig[i]);
}

/* Every shape's lengths, brought into the valid set as --clamp or --shrink
 * say, before anything is embedded: a refused shape writes nothing. */
static int walk_lengths(const char *cmd, elsa_context *ctx, const walk_args *wa, walk_job *j)
{
    const elsa_stats_pca *p = j->p;
    const elsa_topology *t = elsa_store_topology(j->s);
    const size_t E = (size_t)t->E, n = (size_t)wa->n_frames;
    j->Ls = malloc(sizeof(double) * E * n);
    j->betas = malloc(sizeof(double) * E * n);
    j->res = calloc(n, sizeof *j->res);
    j->notes = calloc(n, sizeof *j->notes);
    double *c = calloc((size_t)p->k, sizeof *c), *base = malloc(sizeof(double) * E);
    int code = j->Ls && j->betas && j->res && j->notes && c && base
                   ? CLI_OK : cli_error(cmd, CLI_IO, "out of memory");
    if (!code)
        elsa_stats_pca_shape(p, p->k, c, base, NULL); /* the mean: where --shrink starts */
    for (int i = 0; !code && i < wa->n_frames; i++) {
        double *L = j->Ls + (size_t)i * E;
        walk_coefficients(wa, p, i, c);
        elsa_stats_pca_shape(p, p->k, c, L, j->betas + (size_t)i * E);
        char what[128], note[900];
        walk_shape_name(wa, i, what, sizeof what);
        if (sc_fix_lengths(ctx, t, base, wa->em.examples, L, wa->fix, what, note, sizeof note))
            code = cli_fail(cmd, ctx);
        else if (note[0] && !(j->notes[i] = strdup(note)))
            code = cli_error(cmd, CLI_IO, "out of memory");
        else if (note[0] && !wa->quiet)
            fprintf(stderr, "elsa walk: %s: %s\n", what, note);
    }
    free(c);
    free(base);
    return code;
}

/* The training row nearest the mean in score space: the walk's reference. */
static int64_t walk_reference_row(const elsa_stats_pca *p)
{
    int64_t best = 0;
    double bd = INFINITY;
    for (int64_t i = 0; i < p->n; i++) {
        double d2 = 0;
        for (int32_t m = 0; m < p->k; m++)
            d2 += p->scores[i * p->k + m] * p->scores[i * p->k + m];
        if (d2 < bd) {
            bd = d2;
            best = i;
        }
    }
    return p->rows[best];
}

/* Embeds and writes every shape, one quality line each. */
static int walk_embed(const char *cmd, elsa_context *ctx, walk_args *wa, walk_job *j)
{
    const elsa_stats_pca *p = j->p;
    const elsa_topology *t = elsa_store_topology(j->s);
    elsa_mesh *ref = NULL;
    if (elsa_store_row_mesh(ctx, j->s, walk_reference_row(p), &ref))
        return cli_fail(cmd, ctx);
    if (!p->bending_mean && !wa->quiet)
        fprintf(stderr, "elsa walk: the model has no bending regression; the reference's angles "
                "are the initial guess\n");
    int code = CLI_OK;
    cli_progress prog;
    cli_progress_start(&prog, cmd, wa->n_frames, wa->quiet);
    for (int i = 0; i < wa->n_frames && !code; i++) {
        char name[4200], face_name[4200], label[4300];
        cli_pattern_name(name, sizeof name, wa->output, i);
        cli_progress_note(&prog, i, "embedding %s", name);
        if (wa->faces) {
            cli_pattern_name(face_name, sizeof face_name, wa->faces, i);
            wa->em.faces = face_name;
        }
        const double *beta = p->bending_mean ? j->betas + (size_t)i * t->E : NULL;
        if (sc_embed_write(ctx, &wa->em, t, j->Ls + (size_t)i * t->E, beta, ref->X, name,
                           &j->res[i])) {
            code = cli_fail(cmd, ctx);
            break;
        }
        walk_tally_add(&j->tally, &j->res[i], wa->strict);
        if (wa->coeffs_text)
            snprintf(label, sizeof label, "%s", name);
        else
            snprintf(label, sizeof label, "%s (%+.3g sd)", name, wa->sig[i]);
        if (!wa->quiet && !wa->json)
            sc_print_quality(stdout, label, &j->res[i]);
    }
    wa->em.faces = wa->faces;
    if (!code) {
        cli_progress_step(&prog, wa->n_frames);
        cli_progress_end(&prog);
    }
    elsa_mesh_free(&ref);
    return code;
}

/* --report: one CSV line per shape. */
static int walk_report_write(elsa_context *ctx, const walk_args *wa, const walk_job *j)
{
    cli_out out = {0};
    int rc = cli_out_open(ctx, wa->report, &out);
    if (rc)
        return rc;
    fputs("index,sigma,file,usable,converged,closure_energy,rms_rel,max_rel,rms_rel_edge,"
          "outside,self_intersections,example_intersections,compromise,fixed\n", out.f);
    for (int i = 0; i < wa->n_frames; i++) {
        const elsa_embed_result *r = &j->res[i];
        char name[4200];
        cli_pattern_name(name, sizeof name, wa->output, i);
        fprintf(out.f, "%d,%.17g,", i, wa->coeffs_text ? NAN : wa->sig[i]);
        cli_csv_field(out.f, name);
        fprintf(out.f, ",%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%lld,%lld,%d,", !cli_embed_failed(r),
                r->converged, r->closure_energy_final, r->rms_rel, r->max_rel, r->rms_rel_edge,
                r->outside, (long long)r->self_intersections,
                (long long)r->example_intersections, r->compromise);
        cli_csv_field(out.f, j->notes[i] ? j->notes[i] : "");
        fputc('\n', out.f);
    }
    rc = cli_out_commit(ctx, &out);
    cli_out_abort(&out);
    return rc;
}

static void walk_json(const walk_args *wa, const walk_job *j)
{
    const walk_tally *w = &j->tally;
    printf("{\"model\": ");
    cli_json_string(stdout, j->used);
    printf(", \"mode\": %ld, \"meshes\": [", wa->mode);
    for (int i = 0; i < wa->n_frames; i++) {
        char name[4200];
        cli_pattern_name(name, sizeof name, wa->output, i);
        printf("%s{\"file\": ", i ? ",\n  " : "\n  ");
        cli_json_string(stdout, name);
        if (!wa->coeffs_text)
            printf(", \"sigma\": %.9g", wa->sig[i]);
        printf(", \"fixed\": %s, \"quality\": ", j->notes[i] ? "true" : "false");
        sc_json_quality(stdout, &j->res[i]);
        printf("}");
    }
    printf("],\n \"written\": %d, \"not_converged\": %d, \"poor\": %d, \"worst_max_rel\": "
           "%.6g, \"worst_closure_energy\": %.6g}\n", w->written, w->not_converged, w->poor,
           w->worst_max, w->worst_closure);
}

/* The exit code: CLI_NUMERIC, after saying how many and the first reason,
 * when some embedding is not usable. */
static int walk_verdict(const walk_args *wa, const walk_job *j)
{
    const int failed = j->tally.not_converged + j->tally.poor;
    if (!failed)
        return CLI_OK;
    char why[200] = "";
    for (int i = 0; i < wa->n_frames && !why[0]; i++)
        if (cli_embed_failed(&j->res[i]))
            cli_embed_failure(&j->res[i], why, sizeof why);
    fprintf(stderr, "elsa walk: %d of %d embeddings failed (the first %s)%s\n", failed,
            wa->n_frames, why, wa->strict ? "; those meshes were not written (--strict)" : "");
    return CLI_NUMERIC;
}

int elsa_cmd_walk(int argc, char **argv)
{
    const char *cmd = "walk";
    walk_args wa = {0};
    sc_embedding_init(&wa.em);
    wa.fix = SC_FIX_FAIL;
    int code = walk_parse(argc, argv, &wa);
    elsa_context *ctx = code ? NULL : elsa_context_alloc();
    walk_job j = {0};
    if (!code)
        code = walk_model(cmd, ctx, &wa, &j);
    if (!code)
        code = walk_lengths(cmd, ctx, &wa, &j);
    if (!code)
        code = walk_embed(cmd, ctx, &wa, &j);
    if (!code && wa.report && walk_report_write(ctx, &wa, &j))
        code = cli_fail(cmd, ctx);
    const walk_tally *w = &j.tally;
    if (!code && wa.json && !wa.quiet)
        walk_json(&wa, &j);
    else if (!code && !wa.quiet)
        printf("walk on /results/%s: %d meshes written, worst max_rel %.3g, worst closure "
               "energy %.3g%s\n", j.used, w->written, w->worst_max, w->worst_closure,
               w->not_converged + w->poor ? " (some embeddings failed)" : "");
    if (!code)
        code = walk_verdict(&wa, &j);
    if (j.computed && !code && !wa.quiet)
        model_computed_note(cmd, j.used);
    walk_job_free(&j, wa.n_frames);
    sc_embedding_close(&wa.em);
    walk_args_free(&wa);
    elsa_context_free(&ctx);
    return code == SC_HELP ? CLI_OK : code;
}
