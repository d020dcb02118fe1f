#include "testutil.h"

#include <dirent.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

void tu_assert_close(double a, double b, double eps, const char *ea, const char *eb,
                     const char *file, int line)
{
    if (fabs(a - b) <= eps)
        return;
    print_error("%s = %.17g and %s = %.17g differ by %.3g > %.3g\n", ea, a, eb, b, fabs(a - b),
                eps);
    _fail(file, line);
}

const char *tu_data_path(const char *sub, char *buf, size_t size)
{
    const char *root = getenv("ELSA_DATA");
    if (!root || !*root)
        return NULL;
    snprintf(buf, size, "%s/%s", root, sub);
    struct stat st;
    return stat(buf, &st) == 0 ? buf : NULL;
}

void tu_tmpdir(char *buf, size_t size)
{
    const char *t = getenv("TMPDIR");
    snprintf(buf, size, "%s/elsa-test-XXXXXX", t && *t ? t : "/tmp");
    assert_non_null(mkdtemp(buf));
}

void tu_rmdir_all(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return;
    struct dirent *e;
    char p[4096];
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        snprintf(p, sizeof p, "%s/%s", path, e->d_name);
        struct stat st;
        if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
            tu_rmdir_all(p);
        else
            unlink(p);
    }
    closedir(d);
    rmdir(path);
}

void tu_write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, strlen(text), f), strlen(text));
    assert_int_equal(fclose(f), 0);
}

void tu_flip_double_bit(const char *path, double value)
{
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long size = ftell(f), at = -1;
    unsigned char *bytes = malloc((size_t)size);
    rewind(f);
    assert_int_equal(fread(bytes, 1, (size_t)size, f), (size_t)size);
    for (long i = 0; i + 8 <= size && at < 0; i++)
        if (!memcmp(bytes + i, &value, 8))
            at = i;
    assert_true(at >= 0);
    fseek(f, at, SEEK_SET);
    fputc(bytes[at] ^ 1, f);
    assert_int_equal(fclose(f), 0);
    free(bytes);
}

static elsa_mesh *mesh_from(int V, int F, const double *X, const int32_t *faces)
{
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(NULL, V, F, &m), 0);
    memcpy(m->X, X, sizeof(double) * 3 * (size_t)V);
    memcpy(m->faces, faces, sizeof(int32_t) * 3 * (size_t)F);
    return m;
}

elsa_mesh *tu_tetrahedron(void)
{
    static const double X[] = {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1};
    static const int32_t T[] = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
    return mesh_from(4, 4, X, T);
}

elsa_mesh *tu_octahedron(void)
{
    static const double X[] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
    static const int32_t T[] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    return mesh_from(6, 8, X, T);
}

elsa_mesh *tu_icosahedron(void)
{
    const double p = (1 + sqrt(5.0)) / 2, s = 1 / sqrt(1 + p * p);
    const double X[] = {-1, p, 0, 1, p, 0, -1, -p, 0, 1, -p, 0, 0, -1, p, 0, 1, p,
                        0, -1, -p, 0, 1, -p, p, 0, -1, p, 0, 1, -p, 0, -1, -p, 0, 1};
    static const int32_t T[] = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11,
                                1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                                3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9,
                                4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    elsa_mesh *m = mesh_from(12, 20, X, T);
    for (int i = 0; i < 36; i++)
        m->X[i] *= s;
    return m;
}

elsa_mesh *tu_icosphere(int subdivisions)
{
    elsa_mesh *m = tu_icosahedron();
    for (int s = 0; s < subdivisions; s++) {
        int32_t V = m->V, F = m->F, E = V + F - 2;
        double *X = calloc((size_t)(V + E) * 3, sizeof *X);
        int32_t *T = calloc((size_t)F * 12, sizeof *T);
        int32_t *key = calloc((size_t)E * 2, sizeof *key), *val = calloc((size_t)E, sizeof *val);
        /* edge -> midpoint lookup: a linked list per lower vertex */
        int32_t *head = malloc(sizeof(int32_t) * (size_t)V), *next = malloc(sizeof(int32_t) * (size_t)E);
        for (int i = 0; i < V; i++)
            head[i] = -1;
        memcpy(X, m->X, sizeof(double) * 3 * (size_t)V);
        int32_t nv = V, ne = 0;
        for (int32_t f = 0; f < F; f++) {
            int32_t c[3];
            for (int k = 0; k < 3; k++) {
                int32_t a = m->faces[3 * f + k], b = m->faces[3 * f + (k + 1) % 3];
                int32_t lo = a < b ? a : b, hi = a < b ? b : a, found = -1;
                for (int32_t e = head[lo]; e >= 0; e = next[e])
                    if (key[2 * e + 1] == hi)
                        found = val[e];
                if (found < 0) {
                    double *x = X + 3 * nv, n = 0;
                    for (int d = 0; d < 3; d++) {
                        x[d] = 0.5 * (X[3 * a + d] + X[3 * b + d]);
                        n += x[d] * x[d];
                    }
                    for (int d = 0; d < 3; d++)
                        x[d] /= sqrt(n);
                    key[2 * ne] = lo;
                    key[2 * ne + 1] = hi;
                    val[ne] = nv;
                    next[ne] = head[lo];
                    head[lo] = ne++;
                    found = nv++;
                }
                c[k] = found;
            }
            int32_t a = m->faces[3 * f], b = m->faces[3 * f + 1], cc = m->faces[3 * f + 2];
            int32_t q[12] = {a, c[0], c[2], c[0], b, c[1], c[2], c[1], cc, c[0], c[1], c[2]};
            memcpy(T + 12 * f, q, sizeof q);
        }
        elsa_mesh *n = mesh_from(nv, 4 * F, X, T);
        free(X);
        free(T);
        free(key);
        free(val);
        free(head);
        free(next);
        elsa_mesh_free(&m);
        m = n;
    }
    return m;
}

elsa_mesh *tu_ellipsoid(int subdivisions, double a, double b, double c)
{
    elsa_mesh *m = tu_icosphere(subdivisions);
    for (int32_t i = 0; i < m->V; i++) {
        m->X[3 * i] *= a;
        m->X[3 * i + 1] *= b;
        m->X[3 * i + 2] *= c;
    }
    return m;
}

elsa_mesh *tu_torus(int nu, int nv, double R, double r)
{
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(NULL, nu * nv, 2 * nu * nv, &m), 0);
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
            double *x = m->X + 3 * (i * nv + j);
            x[0] = (R + r * cos(v)) * cos(u);
            x[1] = (R + r * cos(v)) * sin(u);
            x[2] = r * sin(v);
        }
    int32_t f = 0;
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            int32_t a = i * nv + j, b = ((i + 1) % nu) * nv + j;
            int32_t c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
            int32_t q[6] = {a, b, c, a, c, d};
            memcpy(m->faces + 6 * f++, q, sizeof q);
        }
    return m;
}

elsa_mesh *tu_grid(int nx, int ny)
{
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(NULL, (nx + 1) * (ny + 1), 2 * nx * ny, &m), 0);
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            double *x = m->X + 3 * (j * (nx + 1) + i);
            x[0] = (double)i / nx;
            x[1] = (double)j / ny;
            x[2] = 0.3 * sin(2.1 * x[0]) * cos(1.7 * x[1]);
        }
    int32_t f = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int32_t a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
            int32_t q[6] = {a, b, c, a, c, d};
            memcpy(m->faces + 6 * f++, q, sizeof q);
        }
    return m;
}

elsa_mesh *tu_grid_holes(int nx, int ny, int holes)
{
    elsa_mesh *g = tu_grid(nx, ny), *m = NULL;
    int32_t *keep = calloc((size_t)g->F, sizeof *keep), *map = malloc(sizeof *map * g->V);
    assert_true(keep && map);
    int32_t F = 0, V = 0;
    for (int32_t f = 0; f < g->F; f++) {
        int i = (f / 2) % nx, j = (f / 2) / nx, in = 0;
        for (int h = 0; h < holes; h++) /* hole h: cells [2 + 4h, 4 + 4h) x [ny/2 - 1, ny/2 + 1) */
            in |= i >= 2 + 4 * h && i < 4 + 4 * h && j >= ny / 2 - 1 && j < ny / 2 + 1;
        if ((keep[f] = !in))
            F++;
    }
    for (int32_t v = 0; v < g->V; v++)
        map[v] = -1;
    for (int32_t f = 0; f < g->F; f++)
        for (int k = 0; keep[f] && k < 3; k++)
            if (map[g->faces[3 * f + k]] < 0)
                map[g->faces[3 * f + k]] = V++;
    assert_int_equal(elsa_mesh_alloc(NULL, V, F, &m), 0);
    for (int32_t v = 0; v < g->V; v++)
        if (map[v] >= 0)
            memcpy(m->X + 3 * map[v], g->X + 3 * v, 3 * sizeof(double));
    F = 0;
    for (int32_t f = 0; f < g->F; f++)
        if (keep[f]) {
            for (int k = 0; k < 3; k++)
                m->faces[3 * F + k] = map[g->faces[3 * f + k]];
            F++;
        }
    free(keep);
    free(map);
    elsa_mesh_free(&g);
    return m;
}

elsa_mesh *tu_two_tetrahedra(void)
{
    elsa_mesh *t = tu_tetrahedron(), *m = NULL;
    assert_int_equal(elsa_mesh_alloc(NULL, 8, 8, &m), 0);
    for (int i = 0; i < 12; i++) {
        m->X[i] = t->X[i];
        m->X[12 + i] = t->X[i] + (i % 3 == 0 ? 5.0 : 0.0);
        m->faces[i] = t->faces[i];
        m->faces[12 + i] = t->faces[i] + 4;
    }
    elsa_mesh_free(&t);
    return m;
}

void tu_jitter(elsa_mesh *m, double amp, uint64_t seed)
{
    for (int32_t i = 0; i < 3 * m->V; i++)
        m->X[i] += amp * (2 * elsa_splitmix64_uniform(&seed) - 1);
}

static void slurp(const char *path, char *buf, size_t size)
{
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(buf, 1, size - 1, f) : 0;
    buf[n] = '\0';
    if (f)
        fclose(f);
}

int tu_run(const char *dir, const char *const *args, char *out, size_t out_size, char *err,
           size_t err_size)
{
    char o[600], e[600];
    snprintf(o, sizeof o, "%s/stdout.txt", dir);
    snprintf(e, sizeof e, "%s/stderr.txt", dir);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fo = open(o, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int fe = open(e, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fo, 1);
        dup2(fe, 2);
        execv(args[0], (char *const *)args);
        _exit(127);
    }
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    slurp(o, out, out_size);
    slurp(e, err, err_size);
    assert_true(WIFEXITED(status));
    print_message("  $ elsa");
    for (int i = 1; args[i]; i++)
        print_message(" %s", args[i]);
    print_message("  -> %d %s", WEXITSTATUS(status), err[0] ? err : "\n");
    return WEXITSTATUS(status);
}
