/* bench_real: statistical shapes of the real pose sets, embedded three ways
 * and judged by their examples.
 *
 * For each set of ../shared/data present (hand-gestures, horse-poses, cactus,
 * camel-poses; the camel with its duplicated faces dropped and pinched
 * vertices split, as `elsa import --drop-duplicates --split-pinched`):
 *   mean      the mean of every pose;
 *   walk      modes 1-3 of the PCA of every pose at -2 and +2 sd (lengths
 *             outside the valid set clamped, as `elsa walk --clamp`);
 *   loo       every pose left out in turn: the PCA of the others, the pose
 *             projected on all its modes and embedded (judged against the
 *             others: the pose itself, bent as it is, is the plausibility
 *             baseline).
 * Each target is embedded
 *   new       by the default, elsa_embed_plan_embed_target (embed/target.h);
 *   previous  by the plain embedder from the statistic's angles with the
 *             nearest example as reference (elsa_embed_plan_embed: the default
 *             before the targets);
 *   floor     by the position-space fit of the lengths alone from that
 *             reference (elsa_embed_polish, 100 steps: DESIGN.md section 4),
 * and measured: max_rel, per-edge rms, outside (fraction of interior edges
 * bent beyond the examples' range + 0.3 rad), self-intersecting face pairs
 * against the most any example has, usable, CPU seconds (one core).
 *
 * usage: bench_real OUTDIR   (REAL_SETS=hand,horse,cactus,camel picks sets;
 *                             REAL_LOO=N leaves out the first N poses only)
 * Writes OUTDIR/bench_real.csv, OUTDIR/bench_real_summary.md and a contact
 * sheet per set, OUTDIR/real_<set>.png (previous above, new below: mean,
 * mode 1 at -2 and +2 sd, the first pose left out).
 */
#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "figutil.h"

enum { METHOD_NEW, METHOD_PREVIOUS, METHOD_FLOOR, METHODS };
static const char *const method_names[METHODS] = {"new", "previous", "floor"};

typedef struct set_spec {
    const char *name, *folder;
    int repair;       /* drop duplicated faces and split pinched vertices */
    const char *view; /* of its contact sheet (elsa render --view) */
} set_spec;

static const set_spec sets[] = {{"hand", "hand-gestures", 0, "front"},
                                {"horse", "horse-poses", 0, "left"},
                                {"cactus", "cactus", 0, "front"},
                                {"camel", "camel-poses", 1, "left"}};

/* One measured embedding. */
typedef struct result {
    double max_rel, rms_edge, outside, seconds;
    int64_t intersections, examples_intersections;
    int usable;
} result;

/* Totals per set and method. */
typedef struct tally {
    int n, usable, plausible;
    double worst_outside, sum_outside, worst_max, sum_rms, seconds;
} tally;

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The mesh files of folder dir, sorted (*files: n malloc'd paths). */
static int mesh_files(fig *f, const char *dir, char ***files, int64_t *n)
{
    DIR *d = opendir(dir);
    if (!d)
        return elsa_error(f->ctx, ELSA_EIO, "%s: cannot open folder", dir);
    char **v = NULL;
    int64_t k = 0, cap = 0;
    struct dirent *ent;
    int rc = ELSA_OK;
    while (!rc && (ent = readdir(d))) {
        if (ent->d_name[0] == '.' || !elsa_mesh_file_supported(ent->d_name))
            continue;
        if (k == cap) {
            char **w = realloc(v, sizeof *v * (size_t)(cap = cap ? 2 * cap : 32));
            if (!w) {
                rc = ELSA_ENOMEM;
                break;
            }
            v = w;
        }
        size_t len = strlen(dir) + strlen(ent->d_name) + 2;
        if (!(v[k] = malloc(len)))
            rc = ELSA_ENOMEM;
        else
            snprintf(v[k++], len, "%s/%s", dir, ent->d_name);
    }
    closedir(d);
    if (!rc && k)
        qsort(v, (size_t)k, sizeof *v, by_name);
    *files = v;
    *n = k;
    return rc;
}

static void files_free(char **files, int64_t n)
{
    for (int64_t i = 0; i < n; i++)
        free(files[i]);
    free(files);
}

/* The set's meshes in a new store at path (repaired as asked). */
static int import_set(fig *f, const set_spec *sp, const char *path)
{
    char dir[4096];
    if (!fig_data(dir, sizeof dir, sp->folder))
        return 1;
    char **files = NULL;
    int64_t n = 0;
    int rc = mesh_files(f, dir, &files, &n);
    elsa_mesh *m = NULL;
    elsa_manifold *man = NULL;
    elsa_topology *t = NULL;
    elsa_store *s = NULL;
    double *X = NULL;
    elsa_store_options so = elsa_store_options_default();
    so.overwrite = 1;
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.keep_defects = sp->repair; /* the defects the repair fixes */
    for (int64_t i = 0; !rc && i < n; i++) {
        rc = elsa_mesh_read(f->ctx, files[i], &ro, &m, NULL);
        if (!rc && i == 0) {
            elsa_manifold_options mo = elsa_manifold_options_default();
            mo.drop_duplicates = mo.split_pinched = sp->repair;
            rc = elsa_manifold_alloc(f->ctx, m->V, m->F, m->faces, &mo, &man, &t, NULL);
            if (!rc)
                rc = elsa_store_create(f->ctx, path, t, &so, &s);
            if (!rc && !elsa_manifold_is_identity(man))
                rc = elsa_store_source_set(f->ctx, s, man);
            X = rc ? NULL : malloc(sizeof(double) * 3 * (size_t)man->V);
            if (!rc && !X)
                rc = ELSA_ENOMEM;
        }
        if (!rc) {
            elsa_manifold_positions(man, m->X, X);
            char name[256];
            const char *base = strrchr(files[i], '/') ? strrchr(files[i], '/') + 1 : files[i];
            snprintf(name, sizeof name, "%.*s", (int)strcspn(base, "."), base);
            rc = elsa_store_append(f->ctx, s, name, X, files[i]);
        }
        elsa_mesh_free(&m);
    }
    if (!rc)
        rc = elsa_store_commit(f->ctx, &s);
    elsa_store_close(&s);
    free(X);
    elsa_topology_free(&t);
    elsa_manifold_free(&man);
    files_free(files, n);
    return rc ? -fig_fail(f, sp->folder) : 0;
}

/* Measures X against target lengths L and the examples x. */
static void measure(fig *f, const elsa_topology *t, const elsa_stats_examples *x,
                    const double *L, const double *X, double *scratch, result *r)
{
    double rms;
    elsa_embed_length_errors(t, X, L, &rms, &r->max_rel, &r->rms_edge, NULL);
    elsa_mesh_bending_angles(t, X, scratch);
    r->outside =
        elsa_embed_bending_range_outside(x->range, scratch, ELSA_OUTSIDE_MARGIN, NULL, NULL);
    elsa_intersect_report ir = {0};
    if (elsa_mesh_self_intersections(f->ctx, t, X, NULL, &ir)) {
        elsa_context_clear(f->ctx);
        ir.pairs = -1;
    }
    r->intersections = ir.pairs;
    r->examples_intersections = x->intersections;
}

/* The three embeddings of one target into out[method] (V x 3 each). */
static int embed_three(fig *f, const elsa_store *s, elsa_embed_plan *emb, elsa_embed_polisher *pol,
                       elsa_stats_examples *x, const double *L, const double *beta,
                       const double *Xref, double **out, result *res)
{
    const elsa_topology *t = elsa_store_topology(s);
    double *b = malloc(sizeof(double) * (size_t)t->E);
    if (!b)
        return ELSA_ENOMEM;
    elsa_embed_target T;
    elsa_embed_result er;
    double c0 = cpu_now();
    int rc = elsa_stats_examples_target(f->ctx, x, s, L, beta, Xref, &T);
    if (!rc)
        rc = elsa_embed_plan_embed_target(f->ctx, emb, &T, NULL, out[METHOD_NEW], &er);
    res[METHOD_NEW].seconds = cpu_now() - c0;
    res[METHOD_NEW].usable = !rc && elsa_embed_result_usable(&er, NULL, 0);
    if (!rc) {
        memcpy(b, beta, sizeof(double) * (size_t)t->E);
        c0 = cpu_now();
        rc = elsa_embed_plan_embed(f->ctx, emb, L, b, Xref, out[METHOD_PREVIOUS], &er);
        res[METHOD_PREVIOUS].seconds = cpu_now() - c0;
        res[METHOD_PREVIOUS].usable = !rc && er.converged && er.max_rel <= ELSA_EMBED_MAX_REL_USABLE;
    }
    if (!rc) {
        elsa_embed_polish_options po = elsa_embed_polish_options_default();
        po.max_iterations = 100;
        po.stall_window = 0;
        memcpy(out[METHOD_FLOOR], Xref, sizeof(double) * 3 * (size_t)t->V);
        c0 = cpu_now();
        rc = elsa_embed_polish(f->ctx, pol, L, out[METHOD_FLOOR], &po, NULL);
        res[METHOD_FLOOR].seconds = cpu_now() - c0;
        res[METHOD_FLOOR].usable = 1;
    }
    for (int k = 0; !rc && k < METHODS; k++) {
        measure(f, t, x, L, out[k], b, &res[k]);
        if (k != METHOD_FLOOR || 1) {
            int plausible = res[k].outside <= 0.02 &&
                            !(res[k].intersections > res[k].examples_intersections);
            if (k != METHOD_NEW)
                res[k].usable = res[k].usable && plausible;
        }
    }
    free(b);
    return rc;
}

typedef struct bench {
    fig *f;
    FILE *csv;
    const char *set;
    tally tot[METHODS];
    elsa_mesh *sheet[2][4]; /* previous, new: mean, mode 1 -2, +2, first left out */
} bench;

static void record(bench *B, const char *kind, const char *param, const result *res)
{
    for (int k = 0; k < METHODS; k++) {
        const result *r = res + k;
        fprintf(B->csv, "%s,%s,%s,%s,%.6g,%.6g,%.6g,%lld,%lld,%d,%.3f\n", B->set, kind, param,
                method_names[k], r->max_rel, r->rms_edge, r->outside, (long long)r->intersections,
                (long long)r->examples_intersections, r->usable, r->seconds);
        tally *y = B->tot + k;
        y->n++;
        y->usable += r->usable;
        y->plausible += r->outside <= 0.02 && !(r->intersections > r->examples_intersections);
        y->worst_outside = fmax(y->worst_outside, r->outside);
        y->sum_outside += r->outside;
        y->worst_max = fmax(y->worst_max, r->max_rel);
        y->sum_rms += r->rms_edge;
        y->seconds += r->seconds;
    }
    printf("%-6s %-5s %-10s  new: max_rel %.4f rms %.5f outside %.4f si %lld (ex %lld) %s %.2fs"
           " | previous: outside %.4f si %lld %.2fs | floor: max_rel %.4f outside %.4f si %lld\n",
           B->set, kind, param, res[0].max_rel, res[0].rms_edge, res[0].outside,
           (long long)res[0].intersections, (long long)res[0].examples_intersections,
           res[0].usable ? "usable" : "NOT usable", res[0].seconds, res[1].outside,
           (long long)res[1].intersections, res[1].seconds, res[2].max_rel, res[2].outside,
           (long long)res[2].intersections);
}

static void keep_sheet(bench *B, int col, const elsa_topology *t, double **out)
{
    for (int k = 0; k < 2; k++) {
        elsa_mesh_free(&B->sheet[k][col]);
        B->sheet[k][col] = fig_mesh(t, out[k == 0 ? METHOD_PREVIOUS : METHOD_NEW]);
    }
}

/* The row of the selection nearest L in length space. */
static int64_t nearest_row(const elsa_stats_examples *x)
{
    return x->near[0];
}

static int run_mean(bench *B, const elsa_store *s, const elsa_stats_selection *all,
                    elsa_embed_plan *emb, elsa_embed_polisher *pol, elsa_stats_examples *x,
                    double **out)
{
    fig *f = B->f;
    elsa_stats_mean *m = NULL;
    elsa_mesh *ref = NULL;
    result res[METHODS];
    int rc = elsa_stats_mean_run(f->ctx, s, all, NULL, &m);
    if (!rc)
        rc = elsa_store_row_mesh(f->ctx, s, m->nearest_row, &ref);
    if (!rc)
        rc = embed_three(f, s, emb, pol, x, m->lengths, m->bending, ref->X, out, res);
    if (!rc) {
        record(B, "mean", "all", res);
        keep_sheet(B, 0, elsa_store_topology(s), out);
    }
    elsa_mesh_free(&ref);
    elsa_stats_mean_free(&m);
    return rc;
}

static int run_walks(bench *B, const elsa_store *s, const elsa_stats_selection *all,
                     elsa_embed_plan *emb, elsa_embed_polisher *pol, elsa_stats_examples *x,
                     double **out)
{
    fig *f = B->f;
    const elsa_topology *t = elsa_store_topology(s);
    elsa_stats_pca *p = NULL;
    elsa_stats_pca_options po = elsa_stats_pca_options_default();
    po.keep_gram = 0;
    int rc = elsa_stats_pca_run(f->ctx, s, all, &po, &p);
    double *L = malloc(sizeof(double) * (size_t)t->E), *beta = malloc(sizeof(double) * (size_t)t->E);
    double *base = malloc(sizeof(double) * (size_t)t->E);
    double *c = p ? calloc((size_t)p->k, sizeof(double)) : NULL;
    elsa_mesh *ref = NULL;
    if (!rc && (!L || !beta || !base || !c))
        rc = ELSA_ENOMEM;
    if (!rc) {
        elsa_stats_pca_shape(p, p->k, c, base, NULL);
        rc = elsa_stats_examples_target(f->ctx, x, s, base, NULL, NULL,
                                        &(elsa_embed_target){0});
    }
    if (!rc)
        rc = elsa_store_row_mesh(f->ctx, s, nearest_row(x), &ref);
    for (int mode = 1; !rc && mode <= 3 && mode <= p->k; mode++)
        for (int sgn = -1; !rc && sgn <= 1; sgn += 2) {
            memset(c, 0, sizeof(double) * (size_t)p->k);
            c[mode - 1] = 2.0 * sgn * sqrt(p->variances[mode - 1]);
            elsa_stats_pca_shape(p, p->k, c, L, beta);
            char note[800];
            rc = elsa_stats_fix_lengths(f->ctx, t, base, x->length_min, L, ELSA_STATS_FIX_CLAMP,
                                        note, sizeof note);
            result res[METHODS];
            if (!rc)
                rc = embed_three(f, s, emb, pol, x, L, beta, ref->X, out, res);
            if (!rc) {
                char param[32];
                snprintf(param, sizeof param, "m%d %+dsd", mode, 2 * sgn);
                record(B, "walk", param, res);
                if (mode == 1)
                    keep_sheet(B, sgn < 0 ? 1 : 2, t, out);
            }
        }
    elsa_mesh_free(&ref);
    free(L);
    free(beta);
    free(base);
    free(c);
    elsa_stats_pca_free(&p);
    return rc;
}

static int run_loo(bench *B, const elsa_store *s, elsa_embed_plan *emb, elsa_embed_polisher *pol,
                   double **out, int64_t limit)
{
    fig *f = B->f;
    const elsa_topology *t = elsa_store_topology(s);
    const int64_t N = elsa_store_N(s);
    int64_t *rows = malloc(sizeof(int64_t) * (size_t)N);
    double *Lrow = malloc(sizeof(double) * (size_t)t->E), *L = malloc(sizeof(double) * (size_t)t->E);
    double *beta = malloc(sizeof(double) * (size_t)t->E);
    int rc = rows && Lrow && L && beta ? ELSA_OK : ELSA_ENOMEM;
    for (int64_t left = 0; !rc && left < N && left < limit; left++) {
        int64_t n = 0;
        for (int64_t i = 0; i < N; i++)
            if (i != left)
                rows[n++] = i;
        elsa_stats_selection sel = {.n = n, .rows = rows};
        elsa_stats_pca *p = NULL;
        elsa_stats_examples *x = NULL;
        elsa_mesh *ref = NULL;
        elsa_stats_pca_options po = elsa_stats_pca_options_default();
        po.keep_gram = 0;
        rc = elsa_stats_pca_run(f->ctx, s, &sel, &po, &p);
        if (!rc)
            rc = elsa_stats_examples_alloc(f->ctx, s, &sel, 0, 1, &x);
        if (!rc)
            rc = elsa_store_row(f->ctx, s, ELSA_STORE_LENGTHS, left, Lrow);
        double *c = rc ? NULL : malloc(sizeof(double) * (size_t)p->k);
        if (!rc && !c)
            rc = ELSA_ENOMEM;
        if (!rc) {
            elsa_stats_pca_project(p, Lrow, p->k, c, NULL);
            elsa_stats_pca_shape(p, p->k, c, L, beta);
            char note[800];
            rc = elsa_stats_fix_lengths(f->ctx, t, NULL, x->length_min, L, ELSA_STATS_FIX_CLAMP,
                                        note, sizeof note);
        }
        if (!rc)
            rc = elsa_stats_examples_target(f->ctx, x, s, L, NULL, NULL,
                                            &(elsa_embed_target){0});
        if (!rc)
            rc = elsa_store_row_mesh(f->ctx, s, nearest_row(x), &ref);
        result res[METHODS];
        if (!rc)
            rc = embed_three(f, s, emb, pol, x, L, beta, ref->X, out, res);
        if (!rc) {
            /* the pose itself against the others: the baseline */
            elsa_store_row(f->ctx, s, ELSA_STORE_BENDING, left, beta);
            double own =
                elsa_embed_bending_range_outside(x->range, beta, ELSA_OUTSIDE_MARGIN, NULL, NULL);
            char param[300], name[256] = "";
            elsa_store_row_name(f->ctx, s, left, name, sizeof name);
            snprintf(param, sizeof param, "%s (own %.4f)", name, own);
            record(B, "loo", param, res);
            if (left == 0)
                keep_sheet(B, 3, t, out);
        }
        free(c);
        elsa_mesh_free(&ref);
        elsa_stats_examples_free(&x);
        elsa_stats_pca_free(&p);
    }
    free(rows);
    free(Lrow);
    free(L);
    free(beta);
    return rc;
}

static int sheet(bench *B, const char *view)
{
    elsa_render_item items[8];
    int32_t n = 0;
    for (int k = 0; k < 2; k++)
        for (int c = 0; c < 4; c++)
            if (B->sheet[k][c])
                items[n++] = fig_item(B->sheet[k][c], 4 * k + c, k);
    elsa_render_options ro = elsa_render_options_default();
    ro.cols = 4;
    ro.rows = 2;
    ro.fit = ELSA_RENDER_FIT_PANEL;
    elsa_render_view_parse(view, ro.view, ro.up);
    static const char *const caps[8] = {"previous: mean", "previous: mode 1 -2 sd",
                                        "previous: mode 1 +2 sd", "previous: first left out",
                                        "new: mean", "new: mode 1 -2 sd", "new: mode 1 +2 sd",
                                        "new: first left out"};
    ro.captions = caps;
    ro.n_captions = 8;
    char name[64];
    snprintf(name, sizeof name, "real_%s.png", B->set);
    return fig_sheet(B->f, name, items, n, &ro, NULL);
}

static int run_set(fig *f, const set_spec *sp, FILE *csv, FILE *md, int64_t loo)
{
    char path[4200], fname[64];
    snprintf(fname, sizeof fname, "real_%s.h5", sp->name);
    fig_path(f, path, sizeof path, fname);
    int rc = import_set(f, sp, path);
    if (rc > 0) {
        printf("bench_real: %s absent: skipped\n", sp->folder);
        fprintf(md, "| %s | absent | | | | | |\n", sp->name);
        return 0;
    }
    if (rc)
        return -rc;
    bench B = {.f = f, .csv = csv, .set = sp->name};
    elsa_store *s = NULL;
    elsa_stats_selection *all = NULL;
    elsa_stats_examples *x = NULL;
    elsa_embed_plan *emb = NULL;
    elsa_embed_polisher *pol = NULL;
    double *out[METHODS] = {NULL};
    rc = elsa_store_open(f->ctx, path, ELSA_STORE_READ, NULL, &s);
    const elsa_topology *t = rc ? NULL : elsa_store_topology(s);
    if (!rc)
        rc = elsa_stats_selection_all(f->ctx, s, &all);
    if (!rc)
        rc = elsa_stats_examples_alloc(f->ctx, s, all, 0, 1, &x);
    if (!rc)
        rc = elsa_embed_plan_alloc(f->ctx, t, NULL, &emb);
    if (!rc)
        rc = elsa_embed_polisher_alloc(f->ctx, t, &pol);
    for (int k = 0; !rc && k < METHODS; k++)
        if (!(out[k] = malloc(sizeof(double) * 3 * (size_t)t->V)))
            rc = ELSA_ENOMEM;
    if (!rc)
        printf("%s: %lld poses, V %d, E %d; the poses intersect themselves in up to %lld face "
               "pairs\n", sp->name, (long long)elsa_store_N(s), t->V, t->E,
               (long long)x->intersections);
    if (!rc)
        rc = run_mean(&B, s, all, emb, pol, x, out);
    if (!rc)
        rc = run_walks(&B, s, all, emb, pol, x, out);
    if (!rc)
        rc = run_loo(&B, s, emb, pol, out, loo);
    if (!rc)
        rc = sheet(&B, sp->view);
    for (int k = 0; !rc && k < METHODS; k++) {
        const tally *y = B.tot + k;
        fprintf(md, "| %s | %s | %d | %d / %d | %.2f%% / %.2f%% | %.4f / %.3g | %.2f |\n",
                sp->name, method_names[k], y->n, y->plausible, y->usable,
                100 * y->sum_outside / y->n, 100 * y->worst_outside, y->sum_rms / y->n,
                y->worst_max, y->seconds / y->n);
    }
    for (int k = 0; k < 2; k++)
        for (int c = 0; c < 4; c++)
            elsa_mesh_free(&B.sheet[k][c]);
    for (int k = 0; k < METHODS; k++)
        free(out[k]);
    elsa_embed_polisher_free(&pol);
    elsa_embed_plan_free(&emb);
    elsa_stats_examples_free(&x);
    elsa_stats_selection_free(&all);
    elsa_store_close(&s);
    remove(path);
    return rc ? fig_fail(f, sp->name) : 0;
}

int main(int argc, char **argv)
{
    static const char about[] =
        "Means, +-2 sd walks of modes 1-3 and leave-one-out projections of the real pose\n"
        "sets (hand-gestures, horse-poses, cactus, camel-poses), each embedded by the\n"
        "default (statistical targets), the plain embedder and the position-space floor,\n"
        "with outside, self-intersections, max_rel, per-edge rms and CPU time.\n"
        "REAL_SETS=hand,horse,cactus,camel picks sets; REAL_LOO=N leaves out N poses.\n";
    fig f;
    int code = fig_init(&f, "bench_real", about, argc, argv);
    if (code)
        return code;
    const char *only = getenv("REAL_SETS");
    int64_t loo = getenv("REAL_LOO") ? atoll(getenv("REAL_LOO")) : INT64_MAX;
    FILE *csv = fig_open(&f, "bench_real.csv"), *md = fig_open(&f, "bench_real_summary.md");
    if (!csv || !md)
        return fig_done(&f, 4);
    fprintf(csv, "set,kind,param,method,max_rel,rms_rel_edge,outside,self_intersections,"
                 "example_intersections,usable,cpu_seconds\n");
    fprintf(md, "# bench_real: statistical shapes of the real pose sets\n\n"
                "Per set and method, over the mean, the six walks and the leave-one-out "
                "projections: targets, plausible (outside <= 2%% and no more "
                "self-intersections than the poses) / usable, outside mean / worst, per-edge "
                "rms mean / max_rel worst, CPU seconds per target (one core).\n\n"
                "| set | method | targets | plausible / usable | outside | rms / max_rel | s |\n"
                "|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; !code && i < sizeof sets / sizeof *sets; i++)
        if (!only || strstr(only, sets[i].name))
            code = run_set(&f, sets + i, csv, md, loo);
    fclose(csv);
    fclose(md);
    printf("bench_real: %.1f s\n", fig_elapsed(&f));
    return fig_done(&f, code);
}
