/* bench_intersect: self-intersection counts (mesh/intersect.h) on synthetic
 * meshes of 2k to 120k faces and on the real meshes, timed, against a
 * brute-force baseline on the small ones.
 *
 * Synthetic: the bend ellipsoid (elsa synth bend, semi-axes 2.5, 1, 0.8) at
 * four sizes, straight and bent by 90 degrees (neither intersects), and the
 * bent pose with four vertices pushed through the opposite wall (a few
 * intersecting pairs).  Per mesh: pairs, faces in them, candidates (box
 * overlaps tested exactly), the best of REPEATS one-shot calls
 * (elsa_mesh_self_intersections: buffers allocated per call) and of calls
 * through one elsa_intersector (buffers kept), in wall-clock time and in
 * the thread's CPU time (which other processes on a busy machine disturb
 * less).  Up to 8k faces the
 * brute-force baseline tests every pair of faces whose double boxes overlap
 * (all F (F - 1) / 2 box tests) with the same exact predicate, must find
 * the same pairs and prints its time and the ratio.  Then two flat grids of
 * 120k faces, in the plane z = 0 and exactly in the tilted plane z = x + y:
 * every pair of neighbours there is coplanar, which no filter decides (the
 * exact arithmetic's cost).
 *
 * Real (when ELSA_DATA, or ../shared/data, holds them): every mesh of
 * hand-gestures, horse-poses, cactus, spacetime-faces, spot, camel-poses and
 * ict-face (quads split into fans): pairs per mesh and the time.
 *
 * usage: bench_intersect [REPEATS (5)] [--data DIR]
 */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "elsa.h"
#include "synth.h"
#include "usage.h"

static const char usage[] =
    "usage: bench_intersect [REPEATS (5)] [--data DIR]\n"
    "Times elsa_mesh_self_intersections (one-shot) and elsa_intersector (reused\n"
    "buffers), best of REPEATS, on synthetic bend ellipsoids of 2k..120k faces\n"
    "(straight, bent 90 degrees, and bent with four vertices pushed through the\n"
    "opposite wall), with a brute-force baseline (all box pairs, the same exact\n"
    "test) up to 8k faces, and on flat grids of 120k faces (coplanar neighbours:\n"
    "the exact arithmetic's cost); then counts the self-intersections of every\n"
    "real mesh under DIR (default $ELSA_DATA or ../shared/data).\n";

static void die(const elsa_context *ctx, const char *what)
{
    fprintf(stderr, "bench_intersect: %s: %s\n", what, elsa_context_message(ctx));
    exit(1);
}

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "bench_intersect: out of memory\n");
        exit(1);
    }
    return p;
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct timing {
    double wall, cpu; /* best of the repeats, seconds */
} timing;

/* Best-of-repeats times of the one-shot call and of the reused intersector
 * (whose allocation is not timed); the report of the last call. */
static void time_calls(elsa_context *ctx, const elsa_topology *t, const double *X, int repeats,
                       elsa_intersect_report *r, timing *one_shot, timing *reused)
{
    one_shot->wall = one_shot->cpu = reused->wall = reused->cpu = INFINITY;
    for (int i = 0; i < repeats; i++) {
        double c0 = cpu_now();
        if (elsa_mesh_self_intersections(ctx, t, X, NULL, r))
            die(ctx, "self-intersections");
        one_shot->cpu = fmin(one_shot->cpu, cpu_now() - c0);
        one_shot->wall = fmin(one_shot->wall, r->seconds);
    }
    elsa_intersector *it = NULL;
    if (elsa_intersector_alloc(ctx, t, &it))
        die(ctx, "intersector");
    for (int i = 0; i < repeats; i++) {
        double c0 = cpu_now();
        if (elsa_intersector_self_intersections(ctx, it, X, NULL, r))
            die(ctx, "self-intersections");
        reused->cpu = fmin(reused->cpu, cpu_now() - c0);
        reused->wall = fmin(reused->wall, r->seconds);
    }
    elsa_intersector_free(&it);
}

/* All pairs of faces whose double boxes overlap, through the exact pair
 * test: returns the pairs found, *seconds the time. */
static int64_t brute_force(const elsa_topology *t, const double *X, double *seconds)
{
    double t0 = elsa_now();
    double *box = xmalloc(sizeof(double) * 6 * (size_t)t->F);
    for (int32_t f = 0; f < t->F; f++)
        for (int k = 0; k < 3; k++) {
            const int32_t *A = t->faces + 3 * f;
            double a = X[3 * A[0] + k], b = X[3 * A[1] + k], c = X[3 * A[2] + k];
            box[6 * f + k] = fmin(a, fmin(b, c));
            box[6 * f + 3 + k] = fmax(a, fmax(b, c));
        }
    int64_t pairs = 0;
    for (int32_t f = 0; f < t->F; f++)
        for (int32_t g = f + 1; g < t->F; g++) {
            const double *p = box + 6 * f, *q = box + 6 * g;
            if (p[0] <= q[3] && q[0] <= p[3] && p[1] <= q[4] && q[1] <= p[4] && p[2] <= q[5] &&
                q[2] <= p[5])
                pairs += elsa_mesh_face_pair_intersect(t, X, f, g);
        }
    free(box);
    *seconds = elsa_now() - t0;
    return pairs;
}

/* Four vertices spread over the mesh, each moved through the opposite wall
 * (z to -1.5 z). */
static void push_through(int32_t V, double *X)
{
    for (int i = 1; i <= 4; i++) {
        int32_t v = (int32_t)((int64_t)V * i / 5);
        X[3 * v + 2] *= -1.5;
    }
}

static void bench_synthetic(elsa_context *ctx, int repeats)
{
    printf("synthetic bend ellipsoids, best of %d, ms: wall-clock (thread CPU)\n", repeats);
    printf("%-10s %6s %7s %6s %6s %10s %17s %17s %9s %6s\n", "pose", "V", "F", "pairs", "faces",
           "candidates", "one-shot", "reused", "brute", "ratio");
    const int32_t sizes[4] = {1000, 4000, 16000, 60000};
    for (int s = 0; s < 4; s++) {
        elsa_synth_shape_options o = elsa_synth_shape_options_default();
        o.vertices = sizes[s];
        elsa_synth_set *set = NULL;
        elsa_topology *t = NULL;
        if (elsa_synth_bend(ctx, &o, &set) ||
            elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t))
            die(ctx, "bend");
        double *X = xmalloc(sizeof(double) * 3 * (size_t)set->V);
        for (int pose = 0; pose < 3; pose++) {
            if (elsa_synth_set_positions(ctx, set, pose == 0 ? 0 : 1, X))
                die(ctx, "positions");
            if (pose == 2)
                push_through(set->V, X);
            elsa_intersect_report r;
            timing one, re;
            time_calls(ctx, t, X, repeats, &r, &one, &re);
            const char *name = pose == 0 ? "straight" : pose == 1 ? "bent" : "bent+push";
            printf("%-10s %6d %7d %6lld %6d %10lld %8.2f (%6.2f) %8.2f (%6.2f)", name,
                   (int)set->V, (int)set->F, (long long)r.pairs, (int)r.faces,
                   (long long)r.candidates, 1e3 * one.wall, 1e3 * one.cpu, 1e3 * re.wall,
                   1e3 * re.cpu);
            if (set->F <= 8200) {
                double bt;
                int64_t bp = brute_force(t, X, &bt);
                printf(" %9.1f %6.0f%s\n", 1e3 * bt, bt / one.wall,
                       bp == r.pairs ? "" : "  MISMATCH with brute force");
                if (bp != r.pairs)
                    exit(1);
            } else {
                printf(" %9s %6s\n", "-", "-");
            }
        }
        free(X);
        elsa_topology_free(&t);
        elsa_synth_set_free(&set);
    }
}

/* A grid of n x n squares split in two, spacing 2^-8 (exact coordinates),
 * in z = 0 or in z = x + y. */
static void bench_flat(elsa_context *ctx, int repeats)
{
    const int n = 245;
    int32_t V = (n + 1) * (n + 1), F = 2 * n * n;
    double *X = xmalloc(sizeof(double) * 3 * (size_t)V);
    int32_t *faces = xmalloc(sizeof(int32_t) * 3 * (size_t)F);
    for (int j = 0, f = 0; j < n; j++)
        for (int i = 0; i < n; i++, f += 2) {
            int32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            const int32_t q[6] = {a, b, c, a, c, d};
            memcpy(faces + 3 * f, q, sizeof q);
        }
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(ctx, V, F, faces, &t))
        die(ctx, "grid");
    printf("\nflat grids, every pair of neighbours coplanar, best of %d, ms: wall-clock (thread "
           "CPU)\n",
           repeats);
    for (int tilted = 0; tilted < 2; tilted++) {
        for (int j = 0; j <= n; j++)
            for (int i = 0; i <= n; i++) {
                double *x = X + 3 * (j * (n + 1) + i);
                x[0] = i * 0x1p-8;
                x[1] = j * 0x1p-8;
                x[2] = tilted ? x[0] + x[1] : 0;
            }
        elsa_intersect_report r;
        timing one, re;
        time_calls(ctx, t, X, repeats, &r, &one, &re);
        printf("%-10s %6d %7d %6lld %6d %10lld %8.2f (%6.2f) %8.2f (%6.2f)\n",
               tilted ? "z = x + y" : "z = 0", (int)V, (int)F, (long long)r.pairs, (int)r.faces,
               (long long)r.candidates, 1e3 * one.wall, 1e3 * one.cpu, 1e3 * re.wall,
               1e3 * re.cpu);
    }
    elsa_topology_free(&t);
    free(faces);
    free(X);
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The files of dir ending in ext, sorted; *n of them (free each and the
 * array). */
static char **list_files(const char *dir, const char *ext, int *n)
{
    *n = 0;
    DIR *d = opendir(dir);
    if (!d)
        return NULL;
    char **names = NULL;
    int cap = 0;
    struct dirent *e;
    size_t ne = strlen(ext);
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len <= ne || strcmp(e->d_name + len - ne, ext))
            continue;
        if (*n == cap) {
            cap = cap ? 2 * cap : 64;
            char **p = realloc(names, sizeof *names * (size_t)cap);
            if (!p)
                exit(1);
            names = p;
        }
        names[(*n)++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)*n, sizeof *names, compare_names);
    return names;
}

/* Every mesh of one real set: pairs per mesh, faces, time. */
static void bench_real_set(elsa_context *ctx, const char *root, const char *sub, const char *ext,
                           int triangulate)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/%s", root, sub);
    int n = 0;
    char **names = list_files(dir, ext, &n);
    if (!n) {
        printf("%-16s absent\n", sub);
        return;
    }
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = triangulate;
    int64_t total = 0, worst = 0;
    int hit = 0, read = 0;
    double seconds = 0;
    int32_t F = 0;
    printf("%-16s", sub);
    for (int i = 0; i < n; i++) {
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        elsa_mesh *m = NULL;
        elsa_topology *t = NULL;
        elsa_intersect_report r;
        if (elsa_mesh_read(ctx, path, &ro, &m, NULL) ||
            elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t) ||
            elsa_mesh_self_intersections(ctx, t, m->X, NULL, &r)) {
            printf(" [%s: %s]", names[i], elsa_context_message(ctx));
        } else {
            printf(" %lld", (long long)r.pairs);
            if (r.degenerate)
                printf("(+%d degenerate)", (int)r.degenerate);
            total += r.pairs;
            worst = r.pairs > worst ? r.pairs : worst;
            hit += r.pairs > 0;
            seconds += r.seconds;
            F = m->F;
            read++;
        }
        elsa_topology_free(&t);
        elsa_mesh_free(&m);
        free(names[i]);
    }
    free(names);
    printf("\n%-16s %d meshes of %d faces read, %d with intersections, %lld pairs in all, "
           "at most %lld; %.2f ms per mesh\n",
           "", read, (int)F, hit, (long long)total, (long long)worst,
           read ? 1e3 * seconds / read : 0.0);
}

static void bench_real(elsa_context *ctx, const char *root)
{
    printf("\nreal meshes under %s: pairs per mesh (file order)\n", root);
    bench_real_set(ctx, root, "hand-gestures", ".off", 0);
    bench_real_set(ctx, root, "horse-poses", ".obj", 0);
    bench_real_set(ctx, root, "cactus", ".ply", 0);
    bench_real_set(ctx, root, "spacetime-faces", ".ply", 0);
    bench_real_set(ctx, root, "spot", ".obj", 0);
    bench_real_set(ctx, root, "camel-poses", ".obj", 0);
    bench_real_set(ctx, root, "ict-face", ".obj", 1);
}

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    int repeats = 5;
    const char *data = getenv("ELSA_DATA");
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--data") && i + 1 < argc)
            data = argv[++i];
        else if (atoi(argv[i]) > 0)
            repeats = atoi(argv[i]);
        else {
            fputs(usage, stderr);
            return 1;
        }
    }
    if (!data || !*data)
        data = "../shared/data";
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return 1;
    bench_synthetic(ctx, repeats);
    bench_flat(ctx, repeats);
    bench_real(ctx, data);
    elsa_context_free(&ctx);
    return 0;
}
