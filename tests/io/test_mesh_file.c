/* Tests of lib/io/mesh_file: round trips in every format, every refusal of
 * the strict reader provoked on purpose, atomic writes, real data. */
#include "testutil.h"

#include <dirent.h>
#include <float.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <threads.h>
#include <unistd.h>

/* ------------------------------------------------------------ helpers */

static void join(char *buf, size_t size, const char *dir, const char *name)
{
    int n = snprintf(buf, size, "%s/%s", dir, name);
    assert_true(n > 0 && (size_t)n < size);
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    long len = ftell(f);
    assert_true(len >= 0);
    rewind(f);
    char *buf = malloc((size_t)len + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)len, f), (size_t)len);
    buf[len] = 0;
    fclose(f);
    *n = (size_t)len;
    return buf;
}

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

/* Reads path expecting failure with status and a message containing want
 * (and the path, on one line); *out must stay untouched. */
static void expect_read_error(const char *path, const elsa_mesh_file_read_options *o, int status,
                              const char *want)
{
    elsa_context *ctx = elsa_context_alloc();
    assert_non_null(ctx);
    elsa_mesh sentinel, *m = &sentinel;
    elsa_mesh_file_read_info info = {-7, -7};
    int rc = elsa_mesh_read(ctx, path, o, &m, &info);
    const char *msg = elsa_context_message(ctx);
    print_message("    %s -> %s: %s\n", strrchr(path, '/') ? strrchr(path, '/') + 1 : path,
                  elsa_status_name(rc), msg);
    assert_int_equal(rc, status);
    assert_ptr_equal(m, &sentinel);
    assert_int_equal(info.polygons, -7);
    if (!strstr(msg, want))
        fail_msg("message \"%s\" lacks \"%s\"", msg, want);
    assert_non_null(strstr(msg, path));
    assert_null(strchr(msg, '\n'));
    elsa_context_free(&ctx);
}

/* Writes text to dir/name and expects the read to fail as above. */
static void bad_file(const char *dir, const char *name, const char *text,
                     const elsa_mesh_file_read_options *o, int status, const char *want)
{
    char path[4096];
    join(path, sizeof path, dir, name);
    tu_write_file(path, text);
    expect_read_error(path, o, status, want);
}

static elsa_mesh *read_ok(const char *path, const elsa_mesh_file_read_options *o,
                          elsa_mesh_file_read_info *info)
{
    elsa_context *ctx = elsa_context_alloc();
    assert_non_null(ctx);
    elsa_mesh *m = NULL;
    int rc = elsa_mesh_read(ctx, path, o, &m, info);
    if (rc)
        fail_msg("reading %s: %s", path, elsa_context_message(ctx));
    assert_non_null(m);
    elsa_context_free(&ctx);
    return m;
}

static elsa_mesh *good_file(const char *dir, const char *name, const char *text,
                            const elsa_mesh_file_read_options *o, elsa_mesh_file_read_info *info)
{
    char path[4096];
    join(path, sizeof path, dir, name);
    tu_write_file(path, text);
    return read_ok(path, o, info);
}

static void write_ok(const char *path, const elsa_mesh *m, int binary, int precision)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh_file_write_options wo = elsa_mesh_file_write_options_default();
    wo.binary = binary;
    if (precision)
        wo.precision = precision;
    int rc = elsa_mesh_write(ctx, path, m, &wo);
    if (rc)
        fail_msg("writing %s: %s", path, elsa_context_message(ctx));
    elsa_context_free(&ctx);
}

static void assert_faces(const elsa_mesh *m, const int32_t *want, int32_t F)
{
    assert_int_equal(m->F, F);
    for (int32_t i = 0; i < 3 * F; i++)
        if (m->faces[i] != want[i])
            fail_msg("face %d corner %d: got %d, want %d", i / 3, i % 3, m->faces[i], want[i]);
}

/* A jittered icosphere: coordinates no short decimal represents. */
static elsa_mesh *rough_sphere(void)
{
    elsa_mesh *m = tu_icosphere(2);
    tu_jitter(m, 0.0137, 2385);
    return m;
}

/* ----------------------------------------------------------- round trips */

typedef struct {
    const char *ext;
    int binary;
    int kind; /* 0 text doubles, 1 binary doubles, 2 float32 (STL) */
} format_case;

static const format_case formats[] = {
    {"obj", 0, 0}, {"off", 0, 0}, {"ply", 0, 0}, {"ply", 1, 1}, {"stl", 0, 2}, {"stl", 1, 2},
};

static void check_round_trip(const elsa_mesh *a, const elsa_mesh *b, int kind, const char *what)
{
    print_message("    %s: V %d F %d\n", what, b->V, b->F);
    assert_int_equal(a->V, b->V);
    assert_int_equal(a->F, b->F);
    if (kind == 1) {
        assert_memory_equal(a->X, b->X, sizeof(double) * 3 * (size_t)a->V);
        assert_memory_equal(a->faces, b->faces, sizeof(int32_t) * 3 * (size_t)a->F);
        return;
    }
    if (kind == 0) {
        assert_memory_equal(a->faces, b->faces, sizeof(int32_t) * 3 * (size_t)a->F);
        for (int32_t i = 0; i < 3 * a->V; i++)
            if (fabs(a->X[i] - b->X[i]) > 1e-15 * fabs(a->X[i]))
                fail_msg("%s: coordinate %d: %.17g became %.17g", what, i, a->X[i], b->X[i]);
        return;
    }
    /* STL: facet f is face f with its corners in order; the vertex numbering
     * is STL's own, but it must be a bijection onto a's vertices. */
    int32_t *map = malloc(sizeof(int32_t) * (size_t)b->V);
    assert_non_null(map);
    for (int32_t v = 0; v < b->V; v++)
        map[v] = -1;
    for (int32_t i = 0; i < 3 * a->F; i++) {
        int32_t va = a->faces[i], vb = b->faces[i];
        for (int k = 0; k < 3; k++) {
            double x = a->X[3 * va + k], y = b->X[3 * vb + k];
            if (fabs(x - y) > 1e-6 * fmax(1.0, fabs(x)))
                fail_msg("%s: face %d corner %d: coordinate %.17g became %.17g", what, i / 3, i % 3,
                         x, y);
        }
        if (map[vb] < 0)
            map[vb] = va;
        else
            assert_int_equal(map[vb], va);
    }
    free(map);
}

static void test_round_trips(void **state)
{
    (void)state;
    char dir[4096], path[4096];
    tu_tmpdir(dir, sizeof dir);
    elsa_mesh *meshes[2] = {tu_tetrahedron(), rough_sphere()};
    const char *names[2] = {"tetra", "sphere"};
    for (int i = 0; i < 2; i++)
        for (size_t k = 0; k < sizeof formats / sizeof formats[0]; k++) {
            char name[64];
            snprintf(name, sizeof name, "%s%s.%s", names[i], formats[k].binary ? "-bin" : "",
                     formats[k].ext);
            join(path, sizeof path, dir, name);
            write_ok(path, meshes[i], formats[k].binary, 0);
            elsa_mesh_file_read_info info = {0, 0};
            elsa_mesh *b = read_ok(path, NULL, &info);
            assert_int_equal(info.polygons, meshes[i]->F);
            assert_int_equal(info.triangulated, 0);
            check_round_trip(meshes[i], b, formats[k].kind, name);
            elsa_mesh_free(&b);
        }
    /* the text formats are exact, not merely within 1e-15 */
    join(path, sizeof path, dir, "sphere.obj");
    elsa_mesh *b = read_ok(path, NULL, NULL);
    assert_memory_equal(meshes[1]->X, b->X, sizeof(double) * 3 * (size_t)b->V);
    elsa_mesh_free(&b);
    /* binary PLY really is binary and really holds doubles */
    size_t n;
    join(path, sizeof path, dir, "sphere-bin.ply");
    char *bytes = slurp(path, &n);
    assert_non_null(strstr(bytes, "format binary_little_endian 1.0"));
    assert_non_null(strstr(bytes, "property double x"));
    free(bytes);
    join(path, sizeof path, dir, "sphere-bin.stl");
    bytes = slurp(path, &n);
    assert_int_equal(n, 84 + 50 * (size_t)meshes[1]->F);
    free(bytes);
    for (int i = 0; i < 2; i++)
        elsa_mesh_free(&meshes[i]);
    tu_rmdir_all(dir);
}

static void test_precision_option(void **state)
{
    (void)state;
    char dir[4096], path[4096];
    tu_tmpdir(dir, sizeof dir);
    elsa_mesh *a = rough_sphere();
    join(path, sizeof path, dir, "p6.off");
    write_ok(path, a, 0, 6);
    elsa_mesh *b = read_ok(path, NULL, NULL);
    double worst = 0;
    for (int32_t i = 0; i < 3 * a->V; i++)
        worst = fmax(worst, fabs(a->X[i] - b->X[i]) / fmax(fabs(a->X[i]), 1e-3));
    print_message("    precision 6: worst relative error %.3g\n", worst);
    assert_true(worst > 1e-9);
    assert_true(worst <= 5e-6);
    elsa_mesh_free(&b);
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh_file_write_options wo = elsa_mesh_file_write_options_default();
    wo.precision = 0;
    assert_int_equal(elsa_mesh_write(ctx, path, a, &wo), ELSA_EUSAGE);
    elsa_context_free(&ctx);
    elsa_mesh_free(&a);
    tu_rmdir_all(dir);
}

/* File order is kept exactly, including the first vertex of every face. */
static void test_order_preserved(void **state)
{
    (void)state;
    char dir[4096];
    tu_tmpdir(dir, sizeof dir);
    static const int32_t want[] = {3, 1, 2, 2, 1, 0, 0, 3, 2, 1, 3, 0};
    const char *off =
        "OFF\n4 4 0\n2.385 0.125 -1.75\n-0.5 2.0625 0.3\n0.75 -1.5 1.1\n-1.25 -0.4 -0.9\n"
        "3 3 1 2\n3 2 1 0\n3 0 3 2\n3 1 3 0\n";
    const char *obj = "v 2.385 0.125 -1.75\nv -0.5 2.0625 0.3\nv 0.75 -1.5 1.1\nv -1.25 -0.4 -0.9\n"
                      "f 4/1 2/2 3/3\nf -2//1 -3//1 -4//1\nf 1 4 3\nf 2/1/1 4/1/1 1/1/1\n";
    const char *ply =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nelement face 4\n"
        "property list uchar int vertex_indices\nend_header\n"
        "2.385 0.125 -1.75 7\n-0.5 2.0625 0.3 7\n0.75 -1.5 1.1 7\n-1.25 -0.4 -0.9 7\n"
        "3 3 1 2\n3 2 1 0\n3 0 3 2\n3 1 3 0\n";
    const char *texts[] = {off, obj, ply}, *names[] = {"o.off", "o.obj", "o.ply"};
    for (int i = 0; i < 3; i++) {
        elsa_mesh *m = good_file(dir, names[i], texts[i], NULL, NULL);
        assert_int_equal(m->V, 4);
        assert_faces(m, want, 4);
        assert_true(m->X[0] == 2.385 && m->X[3] == -0.5 && m->X[8] == 1.1 && m->X[11] == -0.9);
        elsa_mesh_free(&m);
    }
    tu_rmdir_all(dir);
}

/* --------------------------------------------------------------- refusals */

static const char *tet_vertices = "1 1 1\n1 -1 -1\n-1 1 -1\n-1 -1 1\n";

static void test_truncated(void **state)
{
    (void)state;
    char dir[4096], text[1024];
    tu_tmpdir(dir, sizeof dir);
    bad_file(dir, "tv.off", "OFF\n4 4 0\n1 1 1\n1 -1 -1\n", NULL, ELSA_EINPUT,
             "vertex 2: file ends after 2 of 4 vertices");
    snprintf(text, sizeof text, "OFF\n4 4 0\n%s3 0 1 2\n3 0 3 1\n", tet_vertices);
    bad_file(dir, "tf.off", text, NULL, ELSA_EINPUT, "face 2: file ends after 2 of 4 faces");
    snprintf(text, sizeof text, "OFF\n4 3 0\n%s3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n", tet_vertices);
    bad_file(dir, "extra.off", text, NULL, ELSA_EINPUT, "face 3: content after the 3 faces");
    /* a face colour (OFF allows it; OpenMesh misreads it and blamed face 1) */
    snprintf(text, sizeof text, "OFF\n4 4 0\n%s3 0 1 2\n3 0 3 1 255 0 0\n3 0 2 3\n3 1 3 2\n",
             tet_vertices);
    bad_file(dir, "colour.off", text, NULL, ELSA_EINPUT,
             "face 1: 3 values after the 3 vertex indices (a face colour?)");
    bad_file(
        dir, "tp.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
        "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n",
        NULL, ELSA_EINPUT, "vertex 2: file ends after 2 of 3 vertices");
    bad_file(dir, "hdr.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", NULL, ELSA_EINPUT,
             "header: file ends before 'end_header'");
    bad_file(dir, "counts.off", "OFF\n4\n", NULL, ELSA_EINPUT, "header: expected vertex, face");
    /* binary PLY cut inside the face list */
    char path[4096];
    join(path, sizeof path, dir, "tb.ply");
    elsa_mesh *t = tu_tetrahedron();
    write_ok(path, t, 1, 0);
    size_t n;
    char *bytes = slurp(path, &n);
    write_bytes(path, bytes, n - 5);
    expect_read_error(path, NULL, ELSA_EINPUT, "face 3: file ends after 3 of 4 faces");
    write_bytes(path, bytes, n + 1); /* one byte too many (the NUL) */
    expect_read_error(path, NULL, ELSA_EINPUT, "1 bytes after the last element");
    free(bytes);
    elsa_mesh_free(&t);
    tu_rmdir_all(dir);
}

static void test_out_of_range(void **state)
{
    (void)state;
    char dir[4096], text[1024];
    tu_tmpdir(dir, sizeof dir);
    snprintf(text, sizeof text, "OFF\n4 4 0\n%s3 0 1 2\n3 0 3 9\n3 0 2 3\n3 1 3 2\n", tet_vertices);
    bad_file(dir, "r.off", text, NULL, ELSA_EINPUT,
             "face 1: vertex index 9 out of range 0..3 (line 8)");
    snprintf(text, sizeof text, "OFF\n4 4 0\n%s3 0 1 2\n3 0 -1 1\n3 0 2 3\n3 1 3 2\n",
             tet_vertices);
    bad_file(dir, "n.off", text, NULL, ELSA_EINPUT, "face 1: vertex index -1 out of range 0..3");
    bad_file(dir, "r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 5\n", NULL, ELSA_EINPUT,
             "face 1: vertex index 5 out of range 1..3 (line 5)");
    bad_file(dir, "rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", NULL, ELSA_EINPUT,
             "face 0: relative vertex index -4 out of range -3..-1");
    bad_file(dir, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", NULL, ELSA_EINPUT,
             "face 0: vertex index 0 is invalid");
    bad_file(
        dir, "r.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
        "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
        NULL, ELSA_EINPUT, "face 0: vertex index 3 out of range 0..2");
    bad_file(dir, "tok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3.5\n", NULL, ELSA_EINPUT,
             "face 0: bad vertex index '3.5'");
    tu_rmdir_all(dir);
}

/* A binary little-endian PLY of 3 vertices ("property double x y z", and nx
 * when with_nx) and one triangle; X holds 3 or 4 doubles per vertex. */
static void write_bin_ply3(const char *path, const double *X, int with_nx)
{
    char hdr[512];
    snprintf(hdr, sizeof hdr,
             "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
             "property double y\nproperty double z\n%selement face 1\n"
             "property list uchar int vertex_indices\nend_header\n",
             with_nx ? "property double nx\n" : "");
    unsigned char buf[1024];
    size_t n = strlen(hdr);
    memcpy(buf, hdr, n);
    for (int i = 0; i < 3 * (3 + !!with_nx); i++) {
        uint64_t u;
        memcpy(&u, &X[i], 8);
        for (int b = 0; b < 8; b++)
            buf[n++] = (unsigned char)(u >> (8 * b));
    }
    buf[n++] = 3;
    for (int k = 0; k < 3; k++)
        for (int b = 0; b < 4; b++)
            buf[n++] = (unsigned char)(b == 0 ? k : 0);
    write_bytes(path, buf, n);
}

static void test_non_finite(void **state)
{
    (void)state;
    char dir[4096];
    tu_tmpdir(dir, sizeof dir);
    const char *faces = "3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n";
    char text[1024];
    snprintf(text, sizeof text, "OFF\n4 4 0\n1 1 1\n1 nan -1\n-1 1 -1\n-1 -1 1\n%s", faces);
    bad_file(dir, "nan.off", text, NULL, ELSA_EINPUT,
             "vertex 1: non-finite coordinate 'nan' (line 4)");
    snprintf(text, sizeof text, "OFF\n4 4 0\n1 1 1\n1 -1 -1\n-1 1 -inf\n-1 -1 1\n%s", faces);
    bad_file(dir, "inf.off", text, NULL, ELSA_EINPUT, "vertex 2: non-finite coordinate '-inf'");
    bad_file(dir, "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n", NULL, ELSA_EINPUT,
             "vertex 2: non-finite coordinate '1e999'");
    bad_file(
        dir, "nan.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 NaN\n0 1 0\n3 0 1 2\n",
        NULL, ELSA_EINPUT, "vertex 1: non-finite coordinate 'NaN'");
    bad_file(dir, "short.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", NULL, ELSA_EINPUT,
             "vertex 1: expected 3 coordinates, found 2");
    bad_file(dir, "word.off", "OFF\n3 1 0\n0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n", NULL, ELSA_EINPUT,
             "vertex 1: bad coordinate 'zero'");
    /* binary PLY with a NaN double: built by hand, little endian */
    char path[4096];
    join(path, sizeof path, dir, "nanbin.ply");
    const double X[9] = {0, 0, 0, 1, 0, 0, 0, NAN, 0};
    write_bin_ply3(path, X, 0);
    expect_read_error(path, NULL, ELSA_EINPUT, "vertex 2: non-finite coordinate (nan)");
    tu_rmdir_all(dir);
}

/* A read that spins (OpenMesh's ASCII PLY reader loops forever on a value
 * beyond float range) fails the test after 20 s instead of hanging it. */
static void watchdog_fired(int sig)
{
    (void)sig;
    static const char m[] = "watchdog: a read did not finish within 20 s (OpenMesh spinning?)\n";
    ssize_t w = write(2, m, sizeof m - 1);
    (void)w;
    _exit(1);
}

/* Coordinates beyond FLT_MAX (finite as doubles) are refused by the scan,
 * naming the vertex, before OpenMesh (which reads floats) sees the file:
 * before, ASCII PLY spun forever in OpenMesh and OBJ/OFF blamed a later
 * vertex.  Other per-vertex floats OpenMesh parses (OFF normals and colours,
 * PLY vertex properties, OBJ texture coordinates) likewise. */
static void test_beyond_float(void **state)
{
    (void)state;
    char dir[4096], text[2048], path[4096];
    tu_tmpdir(dir, sizeof dir);
    signal(SIGALRM, watchdog_fired);
    alarm(20);
    const char *faces = "3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n";
    const char *objf = "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
    const char *plyh = "ply\nformat ascii 1.0\nelement vertex 4\nproperty %s x\nproperty %s y\n"
                       "property %s z\n%selement face 4\nproperty list uchar int vertex_indices\n"
                       "end_header\n";
    const char *vals[] = {"1e39", "4e38", "-4e38", "3.4028235e38"};
    for (int i = 0; i < 4; i++) {
        char want[256], name[64];
        /* OFF: vertex 2, z */
        snprintf(want, sizeof want,
                 "vertex 2: coordinate '%s' beyond the float range OpenMesh reads "
                 "(+-3.40282347e+38) (line 5)",
                 vals[i]);
        snprintf(text, sizeof text, "OFF\n4 4 0\n1 1 1\n1 -1 -1\n-1 1 %s\n-1 -1 1\n%s", vals[i],
                 faces);
        snprintf(name, sizeof name, "big%d.off", i);
        bad_file(dir, name, text, NULL, ELSA_EINPUT, want);
        /* OBJ: vertex 0 (the first), x */
        snprintf(want, sizeof want, "vertex 0: coordinate '%s' beyond the float range", vals[i]);
        snprintf(text, sizeof text, "v %s 1 1\nv 1 -1 -1\nv -1 1 -1\nv -1 -1 1\n%s", vals[i],
                 objf);
        snprintf(name, sizeof name, "big%d.obj", i);
        bad_file(dir, name, text, NULL, ELSA_EINPUT, want);
        /* ASCII PLY, float and double properties: vertex 1, y (line 12) */
        for (int d = 0; d < 2; d++) {
            const char *ty = d ? "double" : "float";
            int n = snprintf(text, sizeof text, plyh, ty, ty, ty, "");
            snprintf(text + n, sizeof text - (size_t)n, "1 1 1\n1 %s -1\n-1 1 -1\n-1 -1 1\n%s",
                     vals[i], faces);
            snprintf(want, sizeof want, "vertex 1: coordinate '%s' beyond the float range %s",
                     vals[i], "OpenMesh reads (+-3.40282347e+38) (line 11)");
            snprintf(name, sizeof name, "big%d%d.ply", i, d);
            bad_file(dir, name, text, NULL, ELSA_EINPUT, want);
        }
    }
    /* binary PLY of doubles: vertex 2 */
    join(path, sizeof path, dir, "bigbin.ply");
    double X[12] = {0, 0, 0, 1, 0, 0, 0, 1e39, 0};
    write_bin_ply3(path, X, 0);
    expect_read_error(path, NULL, ELSA_EINPUT,
                      "vertex 2: coordinate 1e+39 beyond the float range OpenMesh reads");
    X[7] = -4e38;
    write_bin_ply3(path, X, 0);
    expect_read_error(path, NULL, ELSA_EINPUT, "vertex 2: coordinate -4e+38 beyond");
    /* the same outside the coordinates */
    double Y[12] = {0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 4e38};
    write_bin_ply3(path, Y, 1);
    expect_read_error(path, NULL, ELSA_EINPUT,
                      "vertex 2: property nx value 4e+38 beyond the float range");
    int n = snprintf(text, sizeof text, plyh, "float", "float", "float", "property float nx\n");
    snprintf(text + n, sizeof text - (size_t)n, "1 1 1 0\n1 -1 -1 1e39\n-1 1 -1 0\n-1 -1 1 0\n%s",
             faces);
    bad_file(dir, "nx.ply", text, NULL, ELSA_EINPUT,
             "vertex 1: property nx value '1e39' beyond the float range OpenMesh reads "
             "(+-3.40282347e+38) (line 12)");
    n = snprintf(text, sizeof text, plyh, "float", "float", "float", "property float nx\n");
    snprintf(text + n, sizeof text - (size_t)n, "1 1 1 0\n1 -1 -1 0\n-1 1 -1 nan\n-1 -1 1 0\n%s",
             faces);
    bad_file(dir, "nxnan.ply", text, NULL, ELSA_EINPUT,
             "vertex 2: non-finite property nx value 'nan' (line 13)");
    snprintf(text, sizeof text, "NOFF\n4 4 0\n1 1 1 0 0 1\n1 -1 -1 0 4e38 0\n-1 1 -1 0 0 1\n"
             "-1 -1 1 0 0 1\n%s", faces);
    bad_file(dir, "n.off", text, NULL, ELSA_EINPUT,
             "vertex 1: value '4e38' beyond the float range OpenMesh reads (+-3.40282347e+38) "
             "(line 4)");
    snprintf(text, sizeof text, "NOFF\n4 4 0\n1 1 1 0 0 1\n1 -1 -1 0 0 1\n-1 1 -1 0 0 1\n"
             "-1 -1 1 nan 0 1\n%s", faces);
    bad_file(dir, "nan.off", text, NULL, ELSA_EINPUT, "vertex 3: non-finite value 'nan' (line 6)");
    snprintf(text, sizeof text, "v 1 1 1\nv 1 -1 -1\nv -1 1 -1\nv -1 -1 1\nvt 0 0\nvt 0 1e39\n%s",
             objf);
    bad_file(dir, "vt.obj", text, NULL, ELSA_EINPUT,
             "texture coordinate 1: value '1e39' beyond the float range OpenMesh reads "
             "(+-3.40282347e+38) (line 6)");
    /* FLT_MAX itself, and values that merely underflow, are read */
    snprintf(text, sizeof text,
             "OFF\n4 4 0\n1 1 3.4028234663852886e38\n1 -1 -1\n-1 1 -1\n-1 -1 1e-50\n%s", faces);
    elsa_mesh *m = good_file(dir, "max.off", text, NULL, NULL);
    assert_true(m->X[2] == (double)FLT_MAX);
    assert_true(m->X[11] == 1e-50);
    elsa_mesh_free(&m);
    alarm(0);
    signal(SIGALRM, SIG_DFL);
    tu_rmdir_all(dir);
}

static void test_polygons(void **state)
{
    (void)state;
    char dir[4096];
    tu_tmpdir(dir, sizeof dir);
    const char *quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    bad_file(dir, "q.obj", quad, NULL, ELSA_EINPUT, "face 0: polygon with 4 vertices");
    elsa_mesh_file_read_options o = elsa_mesh_file_read_options_default();
    o.triangulate = 1;
    elsa_mesh_file_read_info info = {0, 0};
    elsa_mesh *m = good_file(dir, "q.obj", quad, &o, &info);
    static const int32_t q2[] = {0, 1, 2, 0, 2, 3};
    assert_faces(m, q2, 2);
    assert_int_equal(info.polygons, 1);
    assert_int_equal(info.triangulated, 1);
    elsa_mesh_free(&m);
    /* a triangle, a pentagon starting at vertex 5, a quad: fans in file order */
    const char *mixed = "OFF\n8 3 0\n0 0 0\n1 0 0\n2 0.5 0\n1.5 1.5 0\n0.5 1.7 0\n-0.3 0.9 0\n"
                        "-1 0 0\n-1 -1 0\n3 0 1 5\n5 5 1 2 3 4\n4 0 5 6 7\n";
    bad_file(dir, "mixed.off", mixed, NULL, ELSA_EINPUT, "face 1: polygon with 5 vertices");
    m = good_file(dir, "mixed.off", mixed, &o, &info);
    static const int32_t fan[] = {0, 1, 5, 5, 1, 2, 5, 2, 3, 5, 3, 4, 0, 5, 6, 0, 6, 7};
    assert_faces(m, fan, 6);
    assert_int_equal(m->V, 8);
    assert_int_equal(info.polygons, 3);
    assert_int_equal(info.triangulated, 2);
    elsa_mesh_free(&m);
    bad_file(dir, "two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", NULL, ELSA_EINPUT,
             "face 0: 2 vertices, fewer than 3");
    bad_file(dir, "few.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", NULL, ELSA_EINPUT,
             "face 0: expected 3 vertex indices, found 2");
    tu_rmdir_all(dir);
}

static void test_degenerate_faces(void **state)
{
    (void)state;
    char dir[4096], text[1024];
    tu_tmpdir(dir, sizeof dir);
    snprintf(text, sizeof text, "OFF\n4 4 0\n%s3 0 1 2\n3 0 3 1\n3 0 2 2\n3 1 3 2\n", tet_vertices);
    bad_file(dir, "rep.off", text, NULL, ELSA_EINPUT, "face 2: vertex 2 appears twice");
    bad_file(dir, "rep.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 2\n", NULL, ELSA_EINPUT,
             "face 0: vertex 1 appears twice");
    /* duplicated face, in another order and orientation */
    snprintf(text, sizeof text, "OFF\n4 5 0\n%s3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n3 2 1 0\n",
             tet_vertices);
    bad_file(dir, "dup.off", text, NULL, ELSA_EINPUT, "face 4: same vertices as face 0");
    /* duplicated quads, rotated: only the polygon check can see it */
    elsa_mesh_file_read_options o = elsa_mesh_file_read_options_default();
    o.triangulate = 1;
    bad_file(dir, "dupq.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 2 3 4 1\n", &o,
             ELSA_EINPUT, "face 1: same vertices as face 0");
    /* two quads whose fans share a triangle */
    bad_file(dir, "dupt.obj",
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 2 0\nf 1 2 3 4\nf 1 2 3 5\n", &o,
             ELSA_EINPUT, "face 1: its fan triangle (0 1 2) repeats one of face 0");
    /* zero-length edge: vertices 1 and 2 at the same place */
    bad_file(dir, "zero.obj", "v 0 0 0\nv 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\nf 2 3 4\n", NULL,
             ELSA_EINPUT, "face 1: zero-length edge between vertices 1 and 2");
    bad_file(dir, "zero.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 0 0\n4 0 1 2 3\n", &o,
             ELSA_EINPUT, "face 0: zero-length edge between vertices 3 and 0");
    tu_rmdir_all(dir);
}

/* Non-manifold input: OpenMesh "succeeds" with duplicated vertices; the
 * topology check names the culprit. */
static void test_non_manifold(void **state)
{
    (void)state;
    char dir[4096];
    tu_tmpdir(dir, sizeof dir);
    bad_file(dir, "edge3.off",
             "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n", NULL,
             ELSA_EINPUT, "edge (0, 1): shared by more than two faces");
    bad_file(dir, "edge3.obj",
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n", NULL,
             ELSA_EINPUT, "OpenMesh duplicated");
    /* two tetrahedra sharing vertex 0 */
    const char *pinch = "OFF\n7 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n-1 0 0\n0 -1 0\n0 0 -1\n"
                        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 0 5 4\n3 0 4 6\n3 0 6 5\n3 4 5 6\n";
    bad_file(dir, "pinch.off", pinch, NULL, ELSA_EINPUT, "vertex 0: non-manifold (pinched)");
    bad_file(dir, "pinch2.off", pinch, NULL, ELSA_EINPUT, "complex vertex");
    /* a flipped face */
    bad_file(dir, "flip.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n", NULL,
             ELSA_EINPUT, "edge (1, 2): faces 0 and 1 both run 1 -> 2: inconsistent orientation");
    /* a bow tie with no shared edge is manifold enough for OpenMesh: it is
     * read (the caller's topology check refuses it) */
    elsa_mesh *m = good_file(dir, "bowtie.off",
                             "OFF\n5 2 0\n0 0 0\n1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n3 0 1 2\n3 0 3 4\n",
                             NULL, NULL);
    assert_int_equal(m->V, 5);
    elsa_mesh_free(&m);
    tu_rmdir_all(dir);
}

/* keep_defects: the same files are read as they are (for the import's
 * repair or matching), in every format, and the other checks stay. */
static void test_keep_defects(void **state)
{
    (void)state;
    char dir[4096], text[1024], path[4096];
    tu_tmpdir(dir, sizeof dir);
    elsa_mesh_file_read_options o = elsa_mesh_file_read_options_default();
    o.keep_defects = 1;
    /* a pinched vertex: OpenMesh adds a face on copies of its vertices */
    const char *pinch = "OFF\n7 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n-1 0 0\n0 -1 0\n0 0 -1\n"
                        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 0 5 4\n3 0 4 6\n3 0 6 5\n3 4 5 6\n";
    elsa_mesh *m = good_file(dir, "pinch.off", pinch, &o, NULL);
    const int32_t want[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6};
    assert_int_equal(m->V, 7);
    assert_faces(m, want, 8);
    elsa_mesh_free(&m);
    /* a duplicated face (the opposite winding), and a repeated one */
    snprintf(text, sizeof text, "OFF\n4 6 0\n%s3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n3 2 1 0\n"
             "3 0 3 1\n", tet_vertices);
    m = good_file(dir, "dup.off", text, &o, NULL);
    assert_int_equal(m->F, 6);
    assert_int_equal(m->faces[12], 2);
    elsa_mesh_free(&m);
    /* faces wound against their neighbours, as OBJ and as binary PLY */
    m = good_file(dir, "flip.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n", &o,
                  NULL);
    assert_int_equal(m->F, 2);
    assert_int_equal(m->faces[3], 1);
    elsa_mesh *w = NULL;
    join(path, sizeof path, dir, "flip.ply");
    elsa_mesh_file_write_options wo = elsa_mesh_file_write_options_default();
    wo.binary = 1;
    assert_int_equal(elsa_mesh_write(NULL, path, m, &wo), ELSA_OK);
    w = read_ok(path, &o, NULL);
    assert_memory_equal(w->faces, m->faces, sizeof(int32_t) * 6);
    assert_memory_equal(w->X, m->X, sizeof(double) * 12);
    elsa_mesh_free(&w);
    expect_read_error(path, NULL, ELSA_EINPUT, "inconsistent orientation");
    elsa_mesh_free(&m);
    /* an edge of three faces; a flipped face in ASCII STL (merged corners) */
    m = good_file(dir, "edge3.off",
                  "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n",
                  &o, NULL);
    assert_int_equal(m->F, 3);
    elsa_mesh_free(&m);
    const char *stl = "solid flip\n"
                      "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                      "endloop\nendfacet\n"
                      "facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 1 1 0\n"
                      "endloop\nendfacet\nendsolid flip\n";
    bad_file(dir, "flip.stl", stl, NULL, ELSA_EINPUT, "inconsistent orientation");
    m = good_file(dir, "flip.stl", stl, &o, NULL);
    assert_int_equal(m->V, 4);
    assert_int_equal(m->F, 2);
    elsa_mesh_free(&m);
    /* everything else is still refused */
    snprintf(text, sizeof text, "OFF\n4 4 0\n%s3 0 1 2\n3 0 3 1\n3 0 2 2\n3 1 3 2\n", tet_vertices);
    bad_file(dir, "rep.off", text, &o, ELSA_EINPUT, "face 2: vertex 2 appears twice");
    bad_file(dir, "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", &o, ELSA_EINPUT,
             "out of range");
    bad_file(dir, "oneline.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", &o, ELSA_EINPUT,
             "the counts share the 'OFF' line");
    tu_rmdir_all(dir);
}

/* Files our scan accepts but OpenMesh reads differently: the cross-check. */
static void test_openmesh_disagrees(void **state)
{
    (void)state;
    char dir[4096];
    tu_tmpdir(dir, sizeof dir);
    /* OpenMesh 9 reads the counts from the line after 'OFF': counts on the
     * OFF line are refused before it sees the file (a negative first
     * coordinate was a huge vertex count to it: out of memory) */
    bad_file(dir, "oneline.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", NULL, ELSA_EINPUT,
             "the counts share the 'OFF' line");
    bad_file(dir, "negative.off", "OFF 3 1 0\n-1 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", NULL,
             ELSA_EINPUT, "(line 1)");
    /* ... and fails on comment lines */
    bad_file(dir, "comment.off", "# made by hand\nOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", NULL,
             ELSA_EINPUT, "OpenMesh cannot read the file");
    /* a missing material file is only a warning */
    elsa_mesh *m = good_file(
        dir, "mtl.obj", "mtllib nowhere.mtl\nusemtl skin\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        NULL, NULL);
    assert_int_equal(m->F, 1);
    elsa_mesh_free(&m);
    tu_rmdir_all(dir);
}

static void test_files_and_names(void **state)
{
    (void)state;
    char dir[4096], path[4096];
    tu_tmpdir(dir, sizeof dir);
    bad_file(dir, "e.off", "", NULL, ELSA_EINPUT, "file is empty");
    bad_file(dir, "e.obj", "\n  \n", NULL, ELSA_EINPUT, "file is empty");
    bad_file(dir, "e.ply", "", NULL, ELSA_EINPUT, "file is empty");
    bad_file(dir, "e.stl", "", NULL, ELSA_EINPUT, "file is empty");
    bad_file(dir, "nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", NULL, ELSA_EINPUT, ": no faces");
    bad_file(dir, "nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", NULL, ELSA_EINPUT,
             ": no faces");
    bad_file(dir, "notoff.off", "OFX\n3 1 0\n", NULL, ELSA_EINPUT, "header: expected 'OFF'");
    bad_file(dir, "notply.ply", "plx\n", NULL, ELSA_EINPUT, "header: first line is not 'ply'");
    bad_file(dir, "x.xyz", "1 2 3\n", NULL, ELSA_EUSAGE, "unknown mesh file extension");
    bad_file(dir, "noext", "1 2 3\n", NULL, ELSA_EUSAGE, "unknown mesh file extension");
    join(path, sizeof path, dir, "missing.obj");
    expect_read_error(path, NULL, ELSA_EIO, "cannot open: No such file or directory");
    expect_read_error(dir, NULL, ELSA_EUSAGE, "unknown mesh file extension");
    join(path, sizeof path, dir, "folder.obj");
    assert_int_equal(mkdir(path, 0700), 0);
    expect_read_error(path, NULL, ELSA_EIO, "is a directory");
    assert_int_equal(elsa_mesh_file_supported("a/b.OBJ"), 1);
    assert_int_equal(elsa_mesh_file_supported("b.Ply"), 1);
    assert_int_equal(elsa_mesh_file_supported("x.off.gz"), 0);
    assert_int_equal(elsa_mesh_file_supported(".obj"), 0);
    assert_int_equal(elsa_mesh_file_supported("dir.obj/mesh"), 0);
    tu_rmdir_all(dir);
}

static void test_stl(void **state)
{
    (void)state;
    char dir[4096], path[4096];
    tu_tmpdir(dir, sizeof dir);
    elsa_mesh *t = tu_tetrahedron();
    join(path, sizeof path, dir, "t.stl");
    write_ok(path, t, 1, 0);
    size_t n;
    unsigned char *bytes = (unsigned char *)slurp(path, &n);
    assert_int_equal(n, 84 + 4 * 50);
    bytes[80] = 5; /* the facet count */
    write_bytes(path, bytes, n);
    expect_read_error(path, NULL, ELSA_EINPUT,
                      "binary STL declares 5 faces (334 bytes) but the file has 284 bytes");
    bytes[80] = 4;
    write_bytes(path, bytes, n - 50);
    expect_read_error(path, NULL, ELSA_EINPUT, "binary STL declares 4 faces");
    /* a facet with two corners at one place */
    memcpy(bytes + 84 + 50 * 2 + 24, bytes + 84 + 50 * 2 + 12, 12);
    write_bytes(path, bytes, n);
    expect_read_error(path, NULL, ELSA_EINPUT, "face 2: zero-length edge between corners 0 and 1");
    free(bytes);
    const char *facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                        "endloop\nendfacet\n";
    char text[1024];
    snprintf(text, sizeof text, "solid x\n%sendsolid x\n", facet);
    elsa_mesh *m = good_file(dir, "one.stl", text, NULL, NULL);
    assert_int_equal(m->V, 3);
    assert_int_equal(m->F, 1);
    elsa_mesh_free(&m);
    snprintf(text, sizeof text, "solid x\n%s%sendsolid x\n", facet, facet);
    bad_file(dir, "dup.stl", text, NULL, ELSA_EINPUT, "face 1: same vertices as face 0");
    bad_file(dir, "cut.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", NULL,
             ELSA_EINPUT, "face 0: file ends inside the facet");
    bad_file(dir, "nan.stl",
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 nan 0\nvertex 0 1 0\n"
             "endloop\nendfacet\nendsolid x\n",
             NULL, ELSA_EINPUT, "face 0: non-finite coordinate");
    bad_file(dir, "junk.stl", "hello\n", NULL, ELSA_EINPUT, "neither ASCII STL");
    /* three facets on one edge: OpenMesh splits the merged corners again;
     * the message names the edge in STL's own vertex numbering */
    elsa_mesh *e3 = NULL;
    static const double X3[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
    static const int32_t T3[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    assert_int_equal(elsa_mesh_alloc(NULL, 5, 3, &e3), ELSA_OK);
    memcpy(e3->X, X3, sizeof X3);
    memcpy(e3->faces, T3, sizeof T3);
    join(path, sizeof path, dir, "edge3.obj");
    write_ok(path, e3, 0, 0); /* OBJ/OFF/PLY are written as they are */
    expect_read_error(path, NULL, ELSA_EINPUT, "edge (0, 1): shared by more than two faces");
    join(path, sizeof path, dir, "edge3.stl");
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_mesh_write(ctx, path, e3, NULL), ELSA_EUSAGE);
    print_message("    %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), "face 2: OpenMesh cannot hold it"));
    elsa_context_free(&ctx);
    snprintf(text, sizeof text,
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
             "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 0 0 0\n"
             "vertex 0 -1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
             "vertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid x\n");
    bad_file(dir, "edge3.stl", text, NULL, ELSA_EINPUT,
             "edge (0, 1): shared by more than two faces");
    elsa_mesh_free(&e3);
    elsa_mesh_free(&t);
    tu_rmdir_all(dir);
}

/* ----------------------------------------------------------------- writes */

static void test_write_failures(void **state)
{
    (void)state;
    char dir[4096], path[4096];
    tu_tmpdir(dir, sizeof dir);
    elsa_mesh *t = tu_tetrahedron();
    elsa_context *ctx = elsa_context_alloc();
    /* no such folder */
    join(path, sizeof path, dir, "nowhere/t.obj");
    assert_int_equal(elsa_mesh_write(ctx, path, t, NULL), ELSA_EIO);
    print_message("    %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), "No such file or directory"));
    /* an invalid mesh leaves the existing file as it was */
    join(path, sizeof path, dir, "keep.ply");
    tu_write_file(path, "old content\n");
    t->X[4] = NAN;
    assert_int_equal(elsa_mesh_write(ctx, path, t, NULL), ELSA_EUSAGE);
    print_message("    %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), "vertex 1"));
    t->X[4] = -1;
    t->faces[5] = 7;
    assert_int_equal(elsa_mesh_write(ctx, path, t, NULL), ELSA_EUSAGE);
    t->faces[5] = 1;
    /* a coordinate beyond float range (the reader would refuse the file),
     * in every format */
    t->X[7] = -4e38;
    assert_int_equal(elsa_mesh_write(ctx, path, t, NULL), ELSA_EINPUT);
    print_message("    %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx),
                           "vertex 2: coordinate -4e+38 beyond the float range OpenMesh reads "
                           "(+-3.40282347e+38); nothing written"));
    for (size_t i = 0; i < sizeof formats / sizeof formats[0]; i++) {
        char other[4096], name[32];
        snprintf(name, sizeof name, "fresh.%s", formats[i].ext);
        join(other, sizeof other, dir, name);
        elsa_mesh_file_write_options wo = elsa_mesh_file_write_options_default();
        wo.binary = formats[i].binary;
        assert_int_equal(elsa_mesh_write(ctx, other, t, &wo), ELSA_EINPUT);
    }
    t->X[7] = -1;
    size_t n;
    char *back = slurp(path, &n);
    assert_string_equal(back, "old content\n");
    free(back);
    assert_int_equal(count_entries(dir), 1);
    /* rename fails (the target is a folder): the temporary file is removed */
    join(path, sizeof path, dir, "sub.off");
    assert_int_equal(mkdir(path, 0700), 0);
    assert_int_equal(elsa_mesh_write(ctx, path, t, NULL), ELSA_EIO);
    print_message("    %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), "cannot rename"));
    assert_int_equal(count_entries(dir), 2);
    assert_int_equal(count_entries(path), 0);
    /* unknown extension, no faces */
    join(path, sizeof path, dir, "t.xyz");
    assert_int_equal(elsa_mesh_write(ctx, path, t, NULL), ELSA_EUSAGE);
    elsa_mesh empty = {4, 0, t->X, t->faces};
    join(path, sizeof path, dir, "t.obj");
    assert_int_equal(elsa_mesh_write(ctx, path, &empty, NULL), ELSA_EUSAGE);
    assert_int_equal(count_entries(dir), 2);
    /* success replaces the file and keeps its permission bits */
    join(path, sizeof path, dir, "keep.ply");
    assert_int_equal(chmod(path, 0640), 0);
    assert_int_equal(elsa_mesh_write(ctx, path, t, NULL), ELSA_OK);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0640);
    assert_int_equal(count_entries(dir), 2);
    elsa_mesh *b = read_ok(path, NULL, NULL);
    assert_memory_equal(b->X, t->X, sizeof(double) * 12);
    elsa_mesh_free(&b);
    elsa_context_free(&ctx);
    elsa_mesh_free(&t);
    tu_rmdir_all(dir);
}

/* ------------------------------------------------- memory, threads, data */

static void test_allocation_failures(void **state)
{
    (void)state;
    char dir[4096], good[4096], bad[4096];
    tu_tmpdir(dir, sizeof dir);
    elsa_mesh *s = rough_sphere();
    join(good, sizeof good, dir, "s.off");
    write_ok(good, s, 0, 0);
    join(bad, sizeof bad, dir, "edge3.off");
    tu_write_file(bad,
                  "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
    const char *paths[2] = {good, bad};
    for (int p = 0; p < 2; p++) {
        elsa_context *ctx = elsa_context_alloc();
        elsa_context_fail_allocation(ctx, 0, 0);
        elsa_mesh *m = NULL;
        int want = p ? ELSA_EINPUT : ELSA_OK;
        assert_int_equal(elsa_mesh_read(ctx, paths[p], NULL, &m, NULL), want);
        elsa_mesh_free(&m);
        long n = elsa_context_fail_allocation(ctx, 0, 0);
        assert_true(n >= 1);
        /* The good file needs every allocation; the bad one may still report
         * the topology error found before a failed allocation. */
        for (long k = 1; k <= n; k++) {
            elsa_context_fail_allocation(ctx, k, 1);
            int rc = elsa_mesh_read(ctx, paths[p], NULL, &m, NULL);
            if (rc != ELSA_ENOMEM && !(p == 1 && k > 1 && rc == ELSA_EINPUT))
                fail_msg("%s, allocation %ld of %ld failing: %s", paths[p], k, n,
                         elsa_context_message(ctx));
            assert_null(m);
        }
        elsa_context_fail_allocation(ctx, 0, 0);
        elsa_context_free(&ctx);
    }
    elsa_mesh_free(&s);
    tu_rmdir_all(dir);
}

typedef struct {
    const char *good, *bad;
    int errors;
} thread_job;

static int reader_thread(void *arg)
{
    thread_job *j = arg;
    elsa_context *ctx = elsa_context_alloc();
    for (int i = 0; i < 25; i++) {
        elsa_mesh *m = NULL;
        if (elsa_mesh_read(ctx, j->good, NULL, &m, NULL) != ELSA_OK || m->F != 320)
            j->errors++;
        elsa_mesh_free(&m);
        if (elsa_mesh_read(ctx, j->bad, NULL, &m, NULL) != ELSA_EINPUT ||
            !strstr(elsa_context_message(ctx), "edge (0, 1)"))
            j->errors++;
    }
    elsa_context_free(&ctx);
    return 0;
}

static void test_threads(void **state)
{
    (void)state;
    char dir[4096], good[4096], bad[4096];
    tu_tmpdir(dir, sizeof dir);
    elsa_mesh *s = rough_sphere();
    join(good, sizeof good, dir, "s.obj");
    write_ok(good, s, 0, 0);
    join(bad, sizeof bad, dir, "edge3.off");
    tu_write_file(bad,
                  "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
    thrd_t th[4];
    thread_job jobs[4];
    for (int i = 0; i < 4; i++) {
        jobs[i] = (thread_job){good, bad, 0};
        assert_int_equal(thrd_create(&th[i], reader_thread, &jobs[i]), thrd_success);
    }
    for (int i = 0; i < 4; i++) {
        assert_int_equal(thrd_join(th[i], NULL), thrd_success);
        assert_int_equal(jobs[i].errors, 0);
    }
    elsa_mesh_free(&s);
    tu_rmdir_all(dir);
}

static void real(const char *sub, int triangulate, int32_t V, int32_t F, int32_t polygons)
{
    char path[4096];
    TU_REQUIRE_DATA(sub, path);
    elsa_mesh_file_read_options o = elsa_mesh_file_read_options_default();
    o.triangulate = triangulate;
    elsa_mesh_file_read_info info = {0, 0};
    elsa_mesh *m = read_ok(path, &o, &info);
    print_message("    %s: V %d F %d (%d polygons, %d split)\n", sub, m->V, m->F, info.polygons,
                  info.triangulated);
    assert_int_equal(m->V, V);
    assert_int_equal(m->F, F);
    assert_int_equal(info.polygons, polygons);
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_mesh_check(ctx, m), ELSA_OK);
    elsa_context_free(&ctx);
    elsa_mesh_free(&m);
}

static void test_real_spot(void **state)
{
    (void)state;
    real("spot/spot.obj", 0, 2930, 5856, 5856);
    char path[4096], dir[4096], copy[4096];
    TU_REQUIRE_DATA("spot/spot.obj", path);
    elsa_mesh *m = read_ok(path, NULL, NULL);
    /* "f 739/1 735/2 736/3" is the first face; "v 0.348799 -0.334989 -0.0832331" the first vertex
     */
    assert_int_equal(m->faces[0], 738);
    assert_int_equal(m->faces[1], 734);
    assert_int_equal(m->faces[2], 735);
    assert_true(m->X[0] == 0.348799 && m->X[1] == -0.334989 && m->X[2] == -0.0832331);
    tu_tmpdir(dir, sizeof dir);
    join(copy, sizeof copy, dir, "spot.ply");
    write_ok(copy, m, 1, 0);
    elsa_mesh *b = read_ok(copy, NULL, NULL);
    check_round_trip(m, b, 1, "spot as binary PLY");
    elsa_mesh_free(&b);
    elsa_mesh_free(&m);
    tu_rmdir_all(dir);
}

static void test_real_hand(void **state)
{
    (void)state;
    real("hand-gestures/0.off", 0, 1515, 3026, 3026);
}

static void test_real_horse(void **state)
{
    (void)state;
    real("horse-poses/horse-01.obj", 0, 8431, 16843, 16843);
}

static void test_real_cactus(void **state)
{
    (void)state;
    real("cactus/cactus0.ply", 0, 5261, 10518, 10518);
}

static void test_real_ict_face(void **state)
{
    (void)state;
    real("ict-face/neutral.obj", 1, 11248, 22288, 11144);
    char path[4096];
    TU_REQUIRE_DATA("ict-face/neutral.obj", path);
    expect_read_error(path, NULL, ELSA_EINPUT, "face 0: polygon with 4 vertices (the read option triangulate");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trips),     cmocka_unit_test(test_precision_option),
        cmocka_unit_test(test_order_preserved), cmocka_unit_test(test_truncated),
        cmocka_unit_test(test_out_of_range),    cmocka_unit_test(test_non_finite),
        cmocka_unit_test(test_beyond_float),
        cmocka_unit_test(test_polygons),        cmocka_unit_test(test_degenerate_faces),
        cmocka_unit_test(test_non_manifold),    cmocka_unit_test(test_keep_defects),
        cmocka_unit_test(test_openmesh_disagrees),
        cmocka_unit_test(test_files_and_names), cmocka_unit_test(test_stl),
        cmocka_unit_test(test_write_failures),  cmocka_unit_test(test_allocation_failures),
        cmocka_unit_test(test_threads),         cmocka_unit_test(test_real_spot),
        cmocka_unit_test(test_real_hand),       cmocka_unit_test(test_real_horse),
        cmocka_unit_test(test_real_cactus),     cmocka_unit_test(test_real_ict_face),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
