/* bench_import: the cost of the store on top of parsing.
 *
 * Composes 600 meshes of 11,248 vertices from the ICT face model (neutral +
 * a random mix of the 30 identity shapes; triangulated: 22,288 faces), or
 * from a synthetic bumpy grid of about the same size when ../shared/data is
 * absent, writes them to a temporary folder (OBJ with 17 digits, or binary
 * PLY), then times
 *   parse:  elsa_mesh_read of every file, nothing else;
 *   import: what `elsa import` does (prefetching reader, connectivity check,
 *           lengths, bending angles, three compressed rows per mesh, commit
 *           with fsync and rename).
 * Each is run `repeat` times, alternating, best time kept (the files are in
 * the page cache after the first write).  Prints meshes/s, MB/s of input,
 * and the store's cost on top of parsing: import / parse - 1, wall and CPU.
 * Target: under 25%.
 *
 * usage: bench_import [count=600] [obj|ply] [repeat=3] [deflate=0]
 * (ELSA_DATA: data folder)
 */
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "usage.h"
#include "elsa.h"

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(elsa_context *ctx, const char *what)
{
    fprintf(stderr, "bench_import: %s: %s\n", what, elsa_context_message(ctx));
    exit(1);
}

/* The neutral face and 30 identities; *n_basis = 30, or 0 for synthetic. */
static elsa_mesh **load_basis(elsa_context *ctx, int *n_basis)
{
    const char *root = getenv("ELSA_DATA");
    char path[4096];
    elsa_mesh **b = calloc(31, sizeof *b);
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = 1;
    snprintf(path, sizeof path, "%s/ict-face/neutral.obj", root ? root : "../shared/data");
    if (access(path, R_OK) == 0) {
        if (elsa_mesh_read(ctx, path, &ro, &b[0], NULL))
            die(ctx, path);
        for (int i = 0; i < 30; i++) {
            snprintf(path, sizeof path, "%s/ict-face/identity%03d.obj",
                     root ? root : "../shared/data", i);
            if (elsa_mesh_read(ctx, path, &ro, &b[i + 1], NULL))
                die(ctx, path);
        }
        *n_basis = 30;
        return b;
    }
    /* synthetic: a 106 x 106 grid (11,236 vertices) in z = bump */
    int n = 106;
    if (elsa_mesh_alloc(ctx, n * n, 2 * (n - 1) * (n - 1), &b[0]))
        die(ctx, "alloc");
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double *x = b[0]->X + 3 * (j * n + i);
            x[0] = i / (double)(n - 1);
            x[1] = j / (double)(n - 1);
            x[2] = 0.1 * sin(6.0 * x[0]) * cos(5.0 * x[1]);
        }
    int32_t *f = b[0]->faces;
    for (int j = 0; j + 1 < n; j++)
        for (int i = 0; i + 1 < n; i++) {
            int32_t a = j * n + i, c = a + n;
            *f++ = a, *f++ = a + 1, *f++ = c + 1;
            *f++ = a, *f++ = c + 1, *f++ = c;
        }
    *n_basis = 0;
    return b;
}

static const char usage[] =
    "usage: bench_import [COUNT (600)] [obj|ply] [REPEAT (3)] [DEFLATE (0)]\n"
    "Writes COUNT meshes of 11,248 vertices (ICT faces, or a synthetic grid\n"
    "without the data), then times parsing them alone against `elsa import` of\n"
    "the same files, best of REPEAT: meshes/s, MB/s and the store's cost on top\n"
    "of parsing (target under 25%). DEFLATE: the store's compression level.\n";

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    int count = argc > 1 ? atoi(argv[1]) : 600;
    const char *fmt = argc > 2 ? argv[2] : "obj";
    int repeat = argc > 3 ? atoi(argv[3]) : 3;
    elsa_store_options so = elsa_store_options_default();
    if (argc > 4)
        so.deflate = atoi(argv[4]);
    if (count < 1 || repeat < 1 || (strcmp(fmt, "obj") && strcmp(fmt, "ply"))) {
        fputs(usage, stderr);
        return 1;
    }
    elsa_context *ctx = elsa_context_alloc();
    int nb = 0;
    elsa_mesh **basis = load_basis(ctx, &nb);
    elsa_mesh *m = NULL;
    if (elsa_mesh_copy(ctx, basis[0], &m))
        die(ctx, "copy");
    const char *tmp = getenv("TMPDIR");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/elsa-bench-import-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    char **paths = calloc((size_t)count, sizeof *paths);
    elsa_mesh_file_write_options wo = elsa_mesh_file_write_options_default();
    wo.binary = !strcmp(fmt, "ply");
    uint64_t seed = 2385;
    double bytes = 0, t0 = wall();
    size_t n3 = 3 * (size_t)m->V;
    for (int k = 0; k < count; k++) {
        memcpy(m->X, basis[0]->X, n3 * sizeof(double));
        for (int i = 1; i <= nb; i++) {
            double w = 1.2 * (elsa_splitmix64_uniform(&seed) - 0.5);
            for (size_t j = 0; j < n3; j++)
                m->X[j] += w * (basis[i]->X[j] - basis[0]->X[j]);
        }
        if (!nb)
            for (size_t j = 2; j < n3; j += 3)
                m->X[j] += 0.01 * (elsa_splitmix64_uniform(&seed) - 0.5);
        char p[4200];
        snprintf(p, sizeof p, "%s/face%04d.%s", dir, k, fmt);
        if (elsa_mesh_write(ctx, p, m, &wo))
            die(ctx, p);
        struct stat st;
        stat(p, &st);
        bytes += (double)st.st_size;
        paths[k] = strdup(p);
    }
    printf("bench_import: %d meshes (%s, V %d, F %d) as %s, %.1f MB, written in %.1f s\n", count,
           nb ? "ICT face: neutral + random identity mixes" : "synthetic grid", m->V, m->F,
           wo.binary ? "binary PLY (doubles)" : "OBJ (17 digits)", bytes / 1e6, wall() - t0);
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t))
        die(ctx, "topology");
    char store[4200];
    snprintf(store, sizeof store, "%s/space.h5", dir);
    double best_parse = INFINITY, best_import = INFINITY, cpu_parse = 0, cpu_import = 0;
    double store_mb = 0;
    for (int r = 0; r < repeat; r++) {
        /* parse only */
        double w0 = wall(), c0 = cpu();
        for (int k = 0; k < count; k++) {
            elsa_mesh *x = NULL;
            if (elsa_mesh_read(ctx, paths[k], NULL, &x, NULL))
                die(ctx, paths[k]);
            elsa_mesh_free(&x);
        }
        double wp = wall() - w0, cp = cpu() - c0;
        if (wp < best_parse) {
            best_parse = wp;
            cpu_parse = cp;
        }
        /* import, as `elsa import` does it */
        unlink(store);
        w0 = wall();
        c0 = cpu();
        elsa_store_reader *rd = NULL;
        elsa_store *s = NULL;
        if (elsa_store_reader_alloc(ctx, (const char *const *)paths, count, NULL, 2, &rd) ||
            elsa_store_create(ctx, store, t, &so, &s))
            die(ctx, "start import");
        for (int k = 0; k < count; k++) {
            elsa_mesh *x = NULL;
            if (elsa_store_reader_next(ctx, rd, &x, NULL) || !x)
                die(ctx, "read");
            char name[32];
            snprintf(name, sizeof name, "face%04d", k);
            if (elsa_store_append_mesh(ctx, s, name, x, paths[k], 0, NULL))
                die(ctx, name);
            elsa_mesh_free(&x);
        }
        elsa_store_reader_free(&rd);
        if (elsa_store_commit(ctx, &s))
            die(ctx, "commit");
        double wi = wall() - w0, ci = cpu() - c0;
        if (wi < best_import) {
            best_import = wi;
            cpu_import = ci;
        }
        struct stat st;
        stat(store, &st);
        store_mb = (double)st.st_size / 1e6;
        printf("  run %d: parse %.2f s (cpu %.2f), import %.2f s (cpu %.2f)\n", r + 1, wp, cp, wi,
               ci);
    }
    printf("parse only : %6.2f s  %6.1f meshes/s  %6.1f MB/s\n", best_parse, count / best_parse,
           bytes / 1e6 / best_parse);
    printf("import     : %6.2f s  %6.1f meshes/s  %6.1f MB/s  -> store %.1f MB (%.0f%% of raw "
           "float64)\n",
           best_import, count / best_import, bytes / 1e6 / best_import, store_mb,
           100.0 * store_mb * 1e6 /
               ((double)count * (16.0 * t->E + 24.0 * m->V)));
    printf("deflate level %d (shuffle + Fletcher-32 always)\n", so.deflate);
    printf("store cost on top of parsing: wall %+.1f%%, cpu %+.1f%% (target: under 25%% wall)\n",
           100.0 * (best_import / best_parse - 1), 100.0 * (cpu_import / cpu_parse - 1));
    for (int k = 0; k < count; k++) {
        unlink(paths[k]);
        free(paths[k]);
    }
    free(paths);
    unlink(store);
    rmdir(dir);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    for (int i = 0; i < 31; i++)
        elsa_mesh_free(&basis[i]);
    free(basis);
    elsa_context_free(&ctx);
    return 0;
}
