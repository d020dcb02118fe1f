/* bench_targets: what statistical targets of real size cost, on one core,
 * the default (elsa_embed_plan_embed_target) against the plain embedder
 * (elsa_embed_plan_embed, the previous default) in the same run, with the
 * position-space floor of the lengths (DESIGN.md section 4) beside:
 *   midpoint   of two camel poses (21,890 vertices; a centaur has 15,768);
 *   mean       of 100 meshes of the horse (8,431 vertices): random convex
 *              blends of its 11 aligned poses in vertex space;
 *   walk       5 shapes along mode 1 of those 100, -2..2 sd (clamped);
 *   sequence   9 in-betweens of the camel pair (elsa interp, one embedder);
 *   face       the midpoint of a synthetic face of 58,327 vertices, neutral
 *              and happy (open; the paper's Table 1 face size).
 * Each line: CPU seconds (one core, OPENBLAS_NUM_THREADS=1), max_rel (and
 * the floor's), per-edge rms, outside, self-intersections against the
 * examples', for new and previous, and the ratios.
 *
 * usage: bench_targets OUTDIR   (writes OUTDIR/bench_targets.csv and
 *                                OUTDIR/bench_targets_summary.md)
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "figutil.h"

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct measured {
    double seconds, max_rel, rms_edge, outside;
    int64_t intersections;
    int usable;
} measured;

typedef struct line {
    const char *what;
    int32_t V;
    int n;                 /* shapes or frames timed */
    measured m[2];         /* new, previous (worst over the shapes, seconds summed) */
    double floor_max_rel;  /* worst over the shapes */
    double target_seconds; /* the stated bound for the whole line */
    int64_t example_intersections;
} line;

static line line_of(const char *what, int32_t V, double target_seconds)
{
    line ln;
    memset(&ln, 0, sizeof ln);
    ln.what = what;
    ln.V = V;
    ln.target_seconds = target_seconds;
    ln.m[0].intersections = ln.m[1].intersections = -1;
    return ln;
}

static void measure(fig *f, const elsa_topology *t, const elsa_embed_bending_range *range,
                    const double *L, const double *X, double *scratch, measured *m)
{
    double rms, mx, edge;
    elsa_embed_length_errors(t, X, L, &rms, &mx, &edge, NULL);
    elsa_mesh_bending_angles(t, X, scratch);
    double out = elsa_embed_bending_range_outside(range, scratch, ELSA_OUTSIDE_MARGIN, NULL, NULL);
    elsa_intersect_report ir = {0};
    if (elsa_mesh_self_intersections(f->ctx, t, X, NULL, &ir))
        elsa_context_clear(f->ctx);
    m->max_rel = fmax(m->max_rel, mx);
    m->rms_edge = fmax(m->rms_edge, edge);
    m->outside = fmax(m->outside, out);
    m->intersections = ir.pairs > m->intersections ? ir.pairs : m->intersections;
}

/* The camel pair (or NULL when the data is absent): topology, two poses. */
static int camel_pair(fig *f, elsa_topology **t, double **A, double **B)
{
    char pa[4096], pb[4096];
    if (!fig_data(pa, sizeof pa, "camel-poses/camel-01.obj") ||
        !fig_data(pb, sizeof pb, "camel-poses/camel-06.obj"))
        return 1;
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.keep_defects = 1;
    elsa_mesh *ma = NULL, *mb = NULL;
    elsa_manifold *man = NULL;
    elsa_manifold_options mo = elsa_manifold_options_default();
    mo.drop_duplicates = mo.split_pinched = 1;
    int rc = elsa_mesh_read(f->ctx, pa, &ro, &ma, NULL);
    if (!rc)
        rc = elsa_mesh_read(f->ctx, pb, &ro, &mb, NULL);
    if (!rc)
        rc = elsa_manifold_alloc(f->ctx, ma->V, ma->F, ma->faces, &mo, &man, t, NULL);
    if (!rc) {
        *A = malloc(sizeof(double) * 3 * (size_t)man->V);
        *B = malloc(sizeof(double) * 3 * (size_t)man->V);
        if (!*A || !*B)
            rc = ELSA_ENOMEM;
    }
    if (!rc) {
        elsa_manifold_positions(man, ma->X, *A);
        elsa_manifold_positions(man, mb->X, *B);
    }
    elsa_manifold_free(&man);
    elsa_mesh_free(&ma);
    elsa_mesh_free(&mb);
    return rc ? -1 : 0;
}

/* Embeds L (bending targets beta, reference Xref) of the examples x both
 * ways and the floor; accumulates into ln. */
static int both_ways(fig *f, const elsa_topology *t, elsa_embed_plan *emb, elsa_embed_polisher *pol,
                     const elsa_embed_examples *x, const double *L, const double *beta,
                     const double *Xref, line *ln)
{
    double *X = malloc(sizeof(double) * 3 * (size_t)t->V), *b = malloc(sizeof(double) * t->E);
    if (!X || !b) {
        free(X);
        free(b);
        return ELSA_ENOMEM;
    }
    elsa_embed_target T;
    elsa_embed_examples_target(x, L, beta, Xref, &T);
    elsa_embed_result r;
    double c0 = cpu_now();
    int rc = elsa_embed_plan_embed_target(f->ctx, emb, &T, NULL, X, &r);
    ln->m[0].seconds += cpu_now() - c0;
    if (!rc) {
        ln->m[0].usable += elsa_embed_result_usable(&r, NULL, 0);
        measure(f, t, x->range, L, X, b, &ln->m[0]);
        memcpy(b, beta, sizeof(double) * (size_t)t->E);
        c0 = cpu_now();
        rc = elsa_embed_plan_embed(f->ctx, emb, L, b, Xref, X, &r);
        ln->m[1].seconds += cpu_now() - c0;
    }
    if (!rc) {
        measure(f, t, x->range, L, X, b, &ln->m[1]);
        ln->m[1].usable += r.converged && r.max_rel <= ELSA_EMBED_MAX_REL_USABLE &&
                           ln->m[1].outside <= 0.02;
        elsa_embed_polish_options po = elsa_embed_polish_options_default();
        po.max_iterations = 100;
        po.stall_window = 0;
        memcpy(X, Xref, sizeof(double) * 3 * (size_t)t->V);
        rc = elsa_embed_polish(f->ctx, pol, L, X, &po, NULL);
        double rms, mx, edge;
        elsa_embed_length_errors(t, X, L, &rms, &mx, &edge, NULL);
        ln->floor_max_rel = fmax(ln->floor_max_rel, mx);
    }
    ln->n++;
    ln->example_intersections = x->intersections;
    free(X);
    free(b);
    return rc;
}

/* The midpoint of A and B (topology t): targets and reference as elsa
 * embed makes them. */
static int midpoint(fig *f, const elsa_topology *t, const double *A, const double *B, line *ln)
{
    const double *X[2] = {A, B};
    const double w[2] = {0.5, 0.5};
    elsa_embed_examples *x = NULL;
    elsa_embed_plan *emb = NULL;
    elsa_embed_polisher *pol = NULL;
    elsa_interp *s = NULL;
    elsa_interp_options io = elsa_interp_options_default();
    io.mode = ELSA_INTERP_VERTEX;
    double *L = malloc(sizeof(double) * t->E), *beta = malloc(sizeof(double) * t->E);
    double *ref = malloc(sizeof(double) * 3 * (size_t)t->V);
    int rc = L && beta && ref ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        rc = elsa_interp_alloc(f->ctx, t, 2, X, &io, &s);
    if (!rc)
        rc = elsa_interp_targets(f->ctx, s, w, L, beta, NULL);
    if (!rc)
        rc = elsa_interp_blend_positions(f->ctx, t->V, 2, X, w, ref);
    if (!rc)
        rc = elsa_embed_examples_alloc(f->ctx, t, 2, X, 1, &x);
    double c0 = cpu_now();
    if (!rc)
        rc = elsa_embed_plan_alloc(f->ctx, t, NULL, &emb);
    double analysis = cpu_now() - c0;
    if (!rc)
        rc = elsa_embed_polisher_alloc(f->ctx, t, &pol);
    if (!rc)
        rc = both_ways(f, t, emb, pol, x, L, beta, ref, ln);
    ln->m[0].seconds += analysis; /* a one-shot midpoint pays the analysis */
    ln->m[1].seconds += analysis;
    elsa_embed_polisher_free(&pol);
    elsa_embed_plan_free(&emb);
    elsa_embed_examples_free(&x);
    elsa_interp_free(&s);
    free(L);
    free(beta);
    free(ref);
    return rc;
}

/* 100 horse shapes: random convex blends of its 11 aligned poses. */
static int horse_blends(fig *f, int n, elsa_topology **t, double **X)
{
    char dir[4096];
    if (!fig_data(dir, sizeof dir, "horse-poses"))
        return 1;
    static const char *const names[11] = {"horse-reference", "horse-01", "horse-02", "horse-03",
                                          "horse-04", "horse-05", "horse-06", "horse-07",
                                          "horse-08", "horse-09", "horse-10"};
    elsa_mesh *m[11] = {NULL};
    int rc = ELSA_OK;
    for (int k = 0; !rc && k < 11; k++) {
        char p[4200];
        snprintf(p, sizeof p, "%s/%s.obj", dir, names[k]);
        rc = elsa_mesh_read(f->ctx, p, NULL, &m[k], NULL);
        if (!rc && k > 0)
            rc = elsa_rigid_align(f->ctx, m[k]->V, m[k]->X, m[0]->X, NULL);
    }
    if (!rc)
        rc = elsa_topology_alloc(f->ctx, m[0]->V, m[0]->F, m[0]->faces, t);
    const size_t V3 = 3 * (size_t)m[0]->V;
    if (!rc && !(*X = malloc(sizeof(double) * V3 * (size_t)n)))
        rc = ELSA_ENOMEM;
    elsa_rng rng;
    elsa_rng_seed(&rng, 2385);
    for (int i = 0; !rc && i < n; i++) {
        double w[11], sum = 0;
        for (int k = 0; k < 11; k++) { /* a few poses dominate each blend */
            double u = elsa_rng_uniform(&rng);
            w[k] = u * u * u * u;
            sum += w[k];
        }
        double *Xi = *X + (size_t)i * V3;
        for (size_t c = 0; c < V3; c++) {
            double v = 0;
            for (int k = 0; k < 11; k++)
                v += w[k] / sum * m[k]->X[c];
            Xi[c] = v;
        }
    }
    for (int k = 0; k < 11; k++)
        elsa_mesh_free(&m[k]);
    return rc ? -1 : 0;
}

static void print_line(FILE *csv, FILE *md, const line *ln)
{
    const measured *a = ln->m, *b = ln->m + 1;
    printf("%-9s V %6d  %2d x  new %.2f s (max_rel %.4f, floor %.4f: %.2fx; rms %.5f; outside "
           "%.4f; si %lld of %lld; %d usable)  previous %.2f s (max_rel %.4f; outside %.4f; si "
           "%lld; %d usable)  time %.2fx; target %.0f s\n",
           ln->what, ln->V, ln->n, a->seconds, a->max_rel, ln->floor_max_rel,
           a->max_rel / ln->floor_max_rel, a->rms_edge, a->outside, (long long)a->intersections,
           (long long)ln->example_intersections, a->usable, b->seconds, b->max_rel, b->outside,
           (long long)b->intersections, b->usable, a->seconds / b->seconds, ln->target_seconds);
    for (int k = 0; k < 2; k++)
        fprintf(csv, "%s,%d,%d,%s,%.4f,%.6g,%.6g,%.6g,%.6g,%lld,%lld,%d,%.1f\n", ln->what, ln->V,
                ln->n, k ? "previous" : "new", ln->m[k].seconds, ln->m[k].max_rel,
                ln->floor_max_rel, ln->m[k].rms_edge, ln->m[k].outside,
                (long long)ln->m[k].intersections, (long long)ln->example_intersections,
                ln->m[k].usable, ln->target_seconds);
    fprintf(md, "| %s | %d | %d | %.2f (%.0f) | %.4f / %.4f (%.2fx) | %.4f | %lld / %lld | %d | "
                "%.2f | %.4f | %.4f | %lld |\n",
            ln->what, ln->V, ln->n, a->seconds, ln->target_seconds, a->max_rel,
            ln->floor_max_rel, a->max_rel / ln->floor_max_rel, a->outside,
            (long long)a->intersections, (long long)ln->example_intersections, a->usable,
            b->seconds, b->max_rel, b->outside, (long long)b->intersections);
}

/* The mean and the walk of the 100 blends. */
static int blends_lines(fig *f, FILE *csv, FILE *md)
{
    elsa_topology *t = NULL;
    double *X = NULL;
    const int n = 100;
    int rc = horse_blends(f, n, &t, &X);
    if (rc > 0) {
        printf("bench_targets: horse-poses absent: mean and walk skipped\n");
        return 0;
    }
    if (rc < 0)
        return fig_fail(f, "horse blends");
    char path[4200];
    fig_path(f, path, sizeof path, "bench_targets_blends.h5");
    elsa_store *s = NULL;
    elsa_store_options so = elsa_store_options_default();
    so.overwrite = 1;
    rc = elsa_store_create(f->ctx, path, t, &so, &s);
    for (int i = 0; !rc && i < n; i++) {
        char name[32];
        snprintf(name, sizeof name, "blend%03d", i);
        rc = elsa_store_append(f->ctx, s, name, X + (size_t)i * 3 * t->V, NULL);
    }
    if (!rc)
        rc = elsa_store_commit(f->ctx, &s);
    elsa_store_close(&s);
    elsa_stats_selection *all = NULL;
    elsa_stats_examples *x = NULL;
    elsa_stats_mean *m = NULL;
    elsa_stats_pca *p = NULL;
    elsa_embed_plan *emb = NULL;
    elsa_embed_polisher *pol = NULL;
    elsa_embed_examples *ex = NULL;
    double *Xo = malloc(sizeof(double) * 3 * (size_t)t->V), *b = malloc(sizeof(double) * t->E);
    line mean = line_of("mean", t->V, 3), walk = line_of("walk", t->V, 10);
    if (!rc)
        rc = elsa_store_open(f->ctx, path, ELSA_STORE_READ, NULL, &s);
    /* the mean as `elsa mean -o` makes it, timed whole: the examples' pass,
     * the embedder's analysis, the embedding */
    double c0 = cpu_now();
    if (!rc)
        rc = elsa_stats_selection_all(f->ctx, s, &all);
    if (!rc)
        rc = elsa_stats_mean_run(f->ctx, s, all, NULL, &m);
    if (!rc)
        rc = elsa_stats_examples_alloc(f->ctx, s, all, 0, 1, &x);
    if (!rc)
        rc = elsa_embed_plan_alloc(f->ctx, t, NULL, &emb);
    elsa_embed_target T;
    elsa_mesh *ref = NULL;
    if (!rc)
        rc = elsa_store_row_mesh(f->ctx, s, m->nearest_row, &ref);
    if (!rc)
        rc = elsa_stats_examples_target(f->ctx, x, s, m->lengths, m->bending, ref->X, &T);
    elsa_embed_result r;
    if (!rc)
        rc = elsa_embed_plan_embed_target(f->ctx, emb, &T, NULL, Xo, &r);
    mean.m[0].seconds = cpu_now() - c0;
    if (!rc) {
        mean.n = 1;
        mean.m[0].usable = elsa_embed_result_usable(&r, NULL, 0);
        measure(f, t, x->range, m->lengths, Xo, b, &mean.m[0]);
        mean.example_intersections = x->intersections;
        memcpy(b, m->bending, sizeof(double) * t->E);
        c0 = cpu_now();
        rc = elsa_embed_plan_embed(f->ctx, emb, m->lengths, b, ref->X, Xo, &r);
        mean.m[1].seconds = cpu_now() - c0;
    }
    if (!rc) {
        measure(f, t, x->range, m->lengths, Xo, b, &mean.m[1]);
        mean.m[1].usable = r.converged && mean.m[1].outside <= 0.02;
        rc = elsa_embed_polisher_alloc(f->ctx, t, &pol);
    }
    if (!rc) {
        elsa_embed_polish_options po = elsa_embed_polish_options_default();
        po.max_iterations = 100;
        po.stall_window = 0;
        memcpy(Xo, ref->X, sizeof(double) * 3 * (size_t)t->V);
        rc = elsa_embed_polish(f->ctx, pol, m->lengths, Xo, &po, NULL);
        double rms, mx, edge;
        elsa_embed_length_errors(t, Xo, m->lengths, &rms, &mx, &edge, NULL);
        mean.floor_max_rel = mx;
        print_line(csv, md, &mean);
    }
    /* the walk: 5 shapes of mode 1 */
    elsa_stats_pca_options pco = elsa_stats_pca_options_default();
    pco.keep_gram = 0;
    if (!rc)
        rc = elsa_stats_pca_run(f->ctx, s, all, &pco, &p);
    double *L = malloc(sizeof(double) * t->E), *beta = malloc(sizeof(double) * t->E);
    double *c = p ? calloc((size_t)p->k, sizeof(double)) : NULL;
    double *base = malloc(sizeof(double) * t->E);
    if (!rc && (!L || !beta || !c || !base))
        rc = ELSA_ENOMEM;
    if (!rc)
        elsa_stats_pca_shape(p, p->k, c, base, NULL);
    for (int i = 0; !rc && i < 5; i++) {
        c[0] = (-2.0 + i) * sqrt(p->variances[0]);
        elsa_stats_pca_shape(p, p->k, c, L, beta);
        char note[800];
        rc = elsa_stats_fix_lengths(f->ctx, t, base, x->length_min, L, ELSA_STATS_FIX_CLAMP,
                                    note, sizeof note);
        if (!rc)
            rc = elsa_stats_examples_target(f->ctx, x, s, L, beta, ref->X, &T);
        if (!rc) {
            c0 = cpu_now();
            rc = elsa_embed_plan_embed_target(f->ctx, emb, &T, NULL, Xo, &r);
            walk.m[0].seconds += cpu_now() - c0;
        }
        if (!rc) {
            walk.n++;
            walk.m[0].usable += elsa_embed_result_usable(&r, NULL, 0);
            measure(f, t, x->range, L, Xo, b, &walk.m[0]);
            memcpy(b, beta, sizeof(double) * t->E);
            c0 = cpu_now();
            rc = elsa_embed_plan_embed(f->ctx, emb, L, b, ref->X, Xo, &r);
            walk.m[1].seconds += cpu_now() - c0;
        }
        if (!rc) {
            measured one = {0};
            measure(f, t, x->range, L, Xo, b, &one);
            walk.m[1].usable += r.converged && r.max_rel <= 0.5 && one.outside <= 0.02;
            walk.m[1].max_rel = fmax(walk.m[1].max_rel, one.max_rel);
            walk.m[1].rms_edge = fmax(walk.m[1].rms_edge, one.rms_edge);
            walk.m[1].outside = fmax(walk.m[1].outside, one.outside);
            if (one.intersections > walk.m[1].intersections)
                walk.m[1].intersections = one.intersections;
            elsa_embed_polish_options po = elsa_embed_polish_options_default();
            po.max_iterations = 100;
            po.stall_window = 0;
            memcpy(Xo, ref->X, sizeof(double) * 3 * (size_t)t->V);
            rc = elsa_embed_polish(f->ctx, pol, L, Xo, &po, NULL);
            double rms, mx, edge;
            elsa_embed_length_errors(t, Xo, L, &rms, &mx, &edge, NULL);
            walk.floor_max_rel = fmax(walk.floor_max_rel, mx);
        }
    }
    walk.example_intersections = x ? x->intersections : -1;
    if (!rc)
        print_line(csv, md, &walk);
    free(L);
    free(beta);
    free(c);
    free(base);
    free(Xo);
    free(b);
    elsa_mesh_free(&ref);
    elsa_embed_examples_free(&ex);
    elsa_embed_polisher_free(&pol);
    elsa_embed_plan_free(&emb);
    elsa_stats_pca_free(&p);
    elsa_stats_mean_free(&m);
    elsa_stats_examples_free(&x);
    elsa_stats_selection_free(&all);
    elsa_store_close(&s);
    remove(path);
    elsa_topology_free(&t);
    free(X);
    return rc ? fig_fail(f, "mean and walk") : 0;
}

/* 9 in-betweens of the camel pair, default against plain (elsa interp). */
static int sequence_line(fig *f, const elsa_topology *t, const double *A, const double *B,
                         FILE *csv, FILE *md)
{
    line ln = line_of("sequence", t->V, 9);
    const double *X[2] = {A, B};
    elsa_interp_path *path = NULL;
    elsa_embed_examples *x = NULL;
    double *Xf = malloc(sizeof(double) * 3 * (size_t)t->V), *L = malloc(sizeof(double) * t->E);
    double *b = malloc(sizeof(double) * t->E);
    int rc = Xf && L && b ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        rc = elsa_interp_path_linear(f->ctx, 11, 0, 1, &path);
    if (!rc)
        rc = elsa_embed_examples_alloc(f->ctx, t, 2, X, 1, &x);
    for (int k = 0; !rc && k < 2; k++) {
        elsa_interp_options o = elsa_interp_options_default();
        o.plausible = k == 0;
        elsa_interp *s = NULL;
        double c0 = cpu_now();
        rc = elsa_interp_alloc(f->ctx, t, 2, X, &o, &s);
        if (!rc)
            rc = elsa_interp_start(f->ctx, s, path);
        for (int i = 0; !rc && i < 11; i++) {
            elsa_interp_frame fr;
            rc = elsa_interp_next(f->ctx, s, Xf, L, &fr);
            if (!rc && i > 0 && i < 10) {
                measure(f, t, x->range, L, Xf, b, &ln.m[k]);
                ln.m[k].usable += fr.usable && fr.outside <= 0.02 &&
                                  (k == 0 || fr.max_rel <= 0.5);
                if (k == 0)
                    ln.n++;
            }
        }
        ln.m[k].seconds = cpu_now() - c0;
        elsa_interp_free(&s);
    }
    ln.example_intersections = x ? x->intersections : -1;
    ln.floor_max_rel = NAN;
    if (!rc)
        print_line(csv, md, &ln);
    elsa_embed_examples_free(&x);
    elsa_interp_path_free(&path);
    free(Xf);
    free(L);
    free(b);
    return rc ? fig_fail(f, "sequence") : 0;
}

static int face_line(fig *f, FILE *csv, FILE *md)
{
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 1;
    fo.vertices = 58327;
    fo.expressions = (1u << ELSA_SYNTH_NEUTRAL) | (1u << ELSA_SYNTH_HAPPY);
    elsa_synth_set *set = NULL;
    elsa_mesh *A = NULL, *B = NULL;
    elsa_topology *t = NULL;
    int rc = elsa_synth_faces(f->ctx, &fo, &set);
    if (!rc)
        rc = elsa_synth_set_mesh(f->ctx, set, 0, &A);
    if (!rc)
        rc = elsa_synth_set_mesh(f->ctx, set, 1, &B);
    if (!rc)
        rc = elsa_topology_alloc(f->ctx, A->V, A->F, A->faces, &t);
    line ln = line_of("face", t ? t->V : 0, 8);
    if (!rc)
        rc = midpoint(f, t, A->X, B->X, &ln);
    if (!rc)
        print_line(csv, md, &ln);
    elsa_topology_free(&t);
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
    elsa_synth_set_free(&set);
    return rc ? fig_fail(f, "face midpoint") : 0;
}

int main(int argc, char **argv)
{
    static const char about[] =
        "What statistical targets of real size cost on one core, the default against\n"
        "the plain embedder in the same run: a camel midpoint (21,890 vertices), the\n"
        "mean and a 5-shape walk of 100 horse blends (8,431), 9 camel in-betweens, and\n"
        "the midpoint of a 58,327-vertex synthetic face; with the floor's max_rel,\n"
        "outside and self-intersections.  Run with OPENBLAS_NUM_THREADS=1.\n";
    fig f;
    int code = fig_init(&f, "bench_targets", about, argc, argv);
    if (code)
        return code;
    FILE *csv = fig_open(&f, "bench_targets.csv"), *md = fig_open(&f, "bench_targets_summary.md");
    if (!csv || !md)
        return fig_done(&f, 4);
    fprintf(csv, "what,V,n,method,cpu_seconds,max_rel,floor_max_rel,rms_rel_edge,outside,"
                 "self_intersections,example_intersections,usable,target_seconds\n");
    fprintf(md, "# bench_targets: statistical targets of real size, one core\n\n"
                "CPU seconds of the whole line (target in brackets), the worst max_rel "
                "against the floor's, outside and self-intersections (against the examples'), "
                "usable shapes; then the plain embedder (the previous default).\n\n"
                "| what | V | n | new s | max_rel / floor | outside | si | usable | previous "
                "s | max_rel | outside | si |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    elsa_topology *t = NULL;
    double *A = NULL, *B = NULL;
    int have = camel_pair(&f, &t, &A, &B);
    if (have < 0)
        code = fig_fail(&f, "camel poses");
    if (!code && have == 0) {
        line ln = line_of("midpoint", t->V, 2);
        if (midpoint(&f, t, A, B, &ln))
            code = fig_fail(&f, "camel midpoint");
        else
            print_line(csv, md, &ln);
    } else if (!code) {
        printf("bench_targets: camel-poses absent: midpoint and sequence skipped\n");
    }
    if (!code)
        code = blends_lines(&f, csv, md);
    if (!code && have == 0)
        code = sequence_line(&f, t, A, B, csv, md);
    if (!code)
        code = face_line(&f, csv, md);
    elsa_topology_free(&t);
    free(A);
    free(B);
    fclose(csv);
    fclose(md);
    printf("bench_targets: %.1f s\n", fig_elapsed(&f));
    return fig_done(&f, code);
}
