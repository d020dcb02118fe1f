/* bench_reembed: how far from the true bending angles a re-embedding may
 * start (the re-embedding target, on synthetic and real meshes).
 *
 * Each mesh's own edge lengths are embedded from its bending angles
 * perturbed by uniform noise of amplitude a (seeded, independent per edge),
 * for a = 0, 1e-3, 3e-3, 1e-2, 3e-2 and 5e-2 rad, with the Gauss-Newton
 * solver and up to 6 local repairs (elsa_embed_options.repair_rounds), and
 * at 5e-2 also with the L-BFGS baseline (the paper's method, time-limited)
 * and the floor: the direct least-squares fit of vertex positions to the
 * same lengths, started from the reconstruction of the perturbed angles
 * (DESIGN.md section 4).  Per mesh and amplitude it prints how many starts
 * reach closure energy < 1e-20 with max_rel < 1e-9 ("exact"), how many of
 * those give the original back to 1e-9 of its size after a rigid alignment
 * (closed meshes; an open mesh is flexible and gives the flex nearest the
 * guess), the median and worst closure energy, the worst max_rel, the worst
 * aligned RMS distance over the size, and the median time.
 *
 * Meshes: the closed and open synthetic bends of bench_embed at about 2.5k
 * and 10k vertices, and, when the shared data folder is there (ELSA_DATA or
 * --data DIR), spot, a hand, the cactus (closed) and the horse, a Spacetime
 * face and the ICT face (open).  One BLAS thread.
 *
 * usage: bench_reembed [--seeds N] [--lbfgs-seconds S] [--data DIR] [--synthetic-only]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "elsa.h"
#include "synth.h"

extern void openblas_set_num_threads(int) __attribute__((weak));

enum { MAX_SEEDS = 16, SOLVER_GN = 0, SOLVER_LBFGS = 1, SOLVER_FLOOR = 2 };

typedef struct subject {
    char name[48];
    elsa_topology *t;
    double *X;        /* V x 3: the original */
    double *L, *beta; /* its lengths and bending angles */
    double size;      /* bounding-box diagonal */
    int closed;
} subject;

typedef struct outcome {
    double energy, max_rel, shape, seconds; /* shape: aligned RMS / size */
} outcome;

static void die(const elsa_context *ctx, const char *what)
{
    fprintf(stderr, "bench_reembed: %s: %s\n", what, elsa_context_message(ctx));
    exit(1);
}

static void *xmalloc(size_t n)
{
    void *p = malloc(n);
    if (!p) {
        fprintf(stderr, "bench_reembed: out of memory\n");
        exit(1);
    }
    return p;
}

static double diagonal(int32_t V, const double *X)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int32_t i = 0; i < V; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], X[3 * i + k]);
            hi[k] = fmax(hi[k], X[3 * i + k]);
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* Takes ownership of t and X. */
static void subject_init(subject *s, const char *name, elsa_topology *t, double *X)
{
    snprintf(s->name, sizeof s->name, "%s", name);
    s->t = t;
    s->X = X;
    s->L = xmalloc(sizeof(double) * t->E);
    s->beta = xmalloc(sizeof(double) * t->E);
    elsa_mesh_edge_lengths(t, X, s->L);
    elsa_mesh_bending_angles(t, X, s->beta);
    s->size = diagonal(t->V, X);
    s->closed = 1;
    for (int32_t v = 0; v < t->V; v++)
        s->closed &= !t->vertex_boundary[v];
}

static void subject_free(subject *s)
{
    elsa_topology_free(&s->t);
    free(s->X);
    free(s->L);
    free(s->beta);
}

static int subject_synthetic(subject *s, int vertices, int open)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.vertices = vertices;
    so.open = open;
    so.steps = 2;
    so.angle = 60;
    elsa_synth_set *set = NULL;
    elsa_topology *t = NULL;
    if (elsa_synth_bend(ctx, &so, &set) ||
        elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t))
        die(ctx, "synthetic bend");
    double *X = xmalloc(sizeof(double) * 3 * set->V);
    if (elsa_synth_set_positions(ctx, set, set->n - 1, X))
        die(ctx, "positions");
    /* bench_embed's pose B: bent, then deformed non-isometrically */
    elsa_synth_bend_deform(set->V, X);
    char name[48];
    snprintf(name, sizeof name, "bend%d%s", set->V, open ? "-open" : "");
    subject_init(s, name, t, X);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
    return 0;
}

/* 0: read; 1: the file is not there (skipped). */
static int subject_file(subject *s, const char *dir, const char *file, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    FILE *f = fopen(path, "rb");
    if (!f)
        return 1;
    fclose(f);
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = NULL;
    elsa_topology *t = NULL;
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = 1; /* the ICT face is quads */
    if (elsa_mesh_read(ctx, path, &ro, &m, NULL) ||
        elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t))
        die(ctx, path);
    double *X = xmalloc(sizeof(double) * 3 * m->V);
    memcpy(X, m->X, sizeof(double) * 3 * m->V);
    subject_init(s, name, t, X);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
    return 0;
}

static void perturbed(const subject *s, double amplitude, int seed, double *beta)
{
    uint64_t st = 0x5eed0000ULL + (uint64_t)seed * 7919;
    for (int32_t e = 0; e < s->t->E; e++)
        beta[e] = isnan(s->beta[e])
                      ? NAN
                      : s->beta[e] + amplitude * (2 * elsa_splitmix64_uniform(&st) - 1);
}

/* One start: the embed (or the floor) from beta, judged against s. */
static void run_start(const subject *s, elsa_embed_plan *emb, elsa_embed_polisher *floor_fit,
                      elsa_embed_reconstructor *rec, int solver, double *beta, double *X,
                      outcome *o)
{
    elsa_context *ctx = elsa_context_alloc();
    const elsa_topology *t = s->t;
    double t0 = elsa_now();
    if (solver == SOLVER_FLOOR) {
        if (elsa_embed_reconstruct(ctx, rec, s->L, beta, X, NULL))
            die(ctx, "reconstruct");
        elsa_embed_polish_options po = elsa_embed_polish_options_default();
        po.max_iterations = 100;
        po.stall_tol = 1e-3;
        po.stall_window = 10;
        if (elsa_embed_polish(ctx, floor_fit, s->L, X, &po, NULL))
            die(ctx, "floor");
        double *b = xmalloc(sizeof(double) * t->E), *theta = xmalloc(sizeof(double) * 3 * t->F);
        elsa_mesh_bending_angles(t, X, b);
        elsa_mesh_corner_angles(t, s->L, theta);
        o->energy = elsa_embed_closure_energy(t, theta, b, NULL);
        free(b);
        free(theta);
        elsa_embed_length_errors(t, X, s->L, NULL, &o->max_rel, NULL, NULL);
    } else {
        elsa_embed_result r;
        if (elsa_embed_plan_embed(ctx, emb, s->L, beta, NULL, X, &r))
            die(ctx, "embed");
        o->energy = r.closure_energy;
        o->max_rel = r.max_rel;
    }
    o->seconds = elsa_now() - t0;
    double rms = 0;
    if (elsa_rigid_align(ctx, t->V, X, s->X, &rms))
        die(ctx, "align");
    o->shape = rms / s->size;
    elsa_context_free(&ctx);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void report(const subject *s, double amplitude, const char *solver, const outcome *o,
                   int n)
{
    int exact = 0, back = 0;
    double e[MAX_SEEDS], sec[MAX_SEEDS], worst_e = 0, worst_rel = 0, worst_shape = 0;
    for (int i = 0; i < n; i++) {
        int ok = o[i].energy < 1e-20 && o[i].max_rel < 1e-9;
        exact += ok;
        back += ok && o[i].shape < 1e-9;
        e[i] = o[i].energy;
        sec[i] = o[i].seconds;
        worst_e = fmax(worst_e, o[i].energy);
        worst_rel = fmax(worst_rel, o[i].max_rel);
        worst_shape = fmax(worst_shape, o[i].shape);
    }
    char backs[16];
    if (s->closed)
        snprintf(backs, sizeof backs, "%d/%d", back, n);
    else
        snprintf(backs, sizeof backs, "(open)");
    printf("%-18s %-6s %6d %7.0e %-10s %3d/%-3d %-7s %9.2e %9.2e %9.2e %9.2e %7.2f\n", s->name,
           s->closed ? "closed" : "open", s->t->V, amplitude, solver, exact, n, backs,
           median(e, n), worst_e, worst_rel, worst_shape, median(sec, n));
    fflush(stdout);
}

static void bench_subject(const subject *s, int seeds, double lbfgs_s)
{
    static const double amplitudes[] = {0, 1e-3, 3e-3, 1e-2, 3e-2, 5e-2};
    const int namp = (int)(sizeof amplitudes / sizeof *amplitudes);
    elsa_context *ctx = elsa_context_alloc();
    elsa_embed_options go = elsa_embed_options_default();
    go.repair_rounds = 6;
    elsa_embed_options lo = elsa_embed_options_default();
    lo.dihedral.method = ELSA_DIHEDRAL_LBFGS;
    lo.dihedral.max_seconds = lbfgs_s;
    elsa_embed_plan *gn = NULL, *lb = NULL;
    elsa_embed_polisher *floor_fit = NULL;
    elsa_embed_reconstructor *rec = NULL;
    if (elsa_embed_plan_alloc(ctx, s->t, &go, &gn) || elsa_embed_plan_alloc(ctx, s->t, &lo, &lb) ||
        elsa_embed_polisher_alloc(ctx, s->t, &floor_fit) ||
        elsa_embed_reconstructor_alloc(ctx, s->t, &rec))
        die(ctx, s->name);
    double *beta = xmalloc(sizeof(double) * s->t->E), *X = xmalloc(sizeof(double) * 3 * s->t->V);
    outcome o[MAX_SEEDS];
    for (int a = 0; a < namp; a++) {
        int n = amplitudes[a] == 0 ? 1 : seeds;
        int last = a == namp - 1;
        for (int solver = SOLVER_GN; solver <= (last ? SOLVER_FLOOR : SOLVER_GN); solver++) {
            for (int i = 0; i < n; i++) {
                perturbed(s, amplitudes[a], i + 1, beta);
                run_start(s, solver == SOLVER_LBFGS ? lb : gn, floor_fit, rec, solver, beta, X,
                          &o[i]);
            }
            report(s, amplitudes[a], solver == SOLVER_GN ? "gn+repair"
                                     : solver == SOLVER_LBFGS ? "lbfgs" : "floor",
                   o, n);
        }
    }
    free(beta);
    free(X);
    elsa_embed_reconstructor_free(&rec);
    elsa_embed_polisher_free(&floor_fit);
    elsa_embed_plan_free(&gn);
    elsa_embed_plan_free(&lb);
    elsa_context_free(&ctx);
}

static void usage(FILE *f)
{
    fprintf(f, "usage: bench_reembed [--seeds N] [--lbfgs-seconds S] [--data DIR] "
               "[--synthetic-only]\n"
               "Re-embeds meshes from their own lengths, starting from their bending angles\n"
               "perturbed by 0 to 0.05 rad; prints how many starts come back exact.\n"
               "  --seeds N          starts per amplitude (3, at most 16)\n"
               "  --lbfgs-seconds S  time limit of each L-BFGS start (10)\n"
               "  --data DIR         the shared real meshes (default $ELSA_DATA)\n"
               "  --synthetic-only   only the synthetic bends\n");
}

int main(int argc, char **argv)
{
    int seeds = 3, synthetic_only = 0;
    double lbfgs_s = 10;
    const char *data = getenv("ELSA_DATA");
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--seeds") && i + 1 < argc) {
            seeds = atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--lbfgs-seconds") && i + 1 < argc) {
            lbfgs_s = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--data") && i + 1 < argc) {
            data = argv[++i];
        } else if (!strcmp(argv[i], "--synthetic-only")) {
            synthetic_only = 1;
        } else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else {
            usage(stderr);
            return 1;
        }
    }
    if (seeds < 1 || seeds > MAX_SEEDS || !(lbfgs_s > 0)) {
        fprintf(stderr, "bench_reembed: --seeds must be 1..%d and --lbfgs-seconds positive\n",
                MAX_SEEDS);
        return 1;
    }
    if (openblas_set_num_threads)
        openblas_set_num_threads(1);
    printf("elsa %s bench_reembed: own lengths from perturbed bending angles; %d starts per "
           "amplitude, up to 6 repairs, L-BFGS limited to %.0f s; one BLAS thread\n",
           elsa_version(), seeds, lbfgs_s);
    printf("exact: closure < 1e-20 and max_rel < 1e-9; original: also aligned RMS < 1e-9 of "
           "the size (closed meshes)\n\n");
    printf("%-18s %-6s %6s %7s %-10s %7s %-7s %9s %9s %9s %9s %7s\n", "mesh", "kind", "V", "amp",
           "solver", "exact", "orig", "E_median", "E_worst", "max_rel", "shape", "time_s");
    subject s;
    static const int sizes[] = {2500, 10000};
    for (int i = 0; i < 2; i++)
        for (int open = 0; open < 2; open++) {
            subject_synthetic(&s, sizes[i], open);
            bench_subject(&s, seeds, lbfgs_s);
            subject_free(&s);
        }
    static const char *files[][2] = {
        {"spot/spot.obj", "spot"},
        {"hand-gestures/0.off", "hand-0"},
        {"cactus/cactus0.ply", "cactus-0"},
        {"horse-poses/horse-reference.obj", "horse"},
        {"spacetime-faces/neutral.ply", "spacetime-neutral"},
        {"ict-face/neutral.obj", "ict-neutral"},
    };
    if (synthetic_only)
        return 0;
    if (!data) {
        printf("\nreal meshes skipped: no --data DIR and ELSA_DATA is not set\n");
        return 0;
    }
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        if (subject_file(&s, data, files[i][0], files[i][1])) {
            printf("%-18s skipped: %s/%s is not there\n", files[i][1], data, files[i][0]);
            continue;
        }
        bench_subject(&s, seeds, lbfgs_s);
        subject_free(&s);
    }
    return 0;
}
