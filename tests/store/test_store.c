/* The shape-space store: round trips, labels, results, refusals of bad
 * files, connectivity checks, appends. */
#include "testutil.h"

#include "store/store_internal.h"

#include <fcntl.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define NSHAPES 5

/* A small set: a closed sphere-like mesh or an open grid, jittered per row
 * with "high-entropy" amplitudes. */
static elsa_mesh *shape(int open, int i)
{
    elsa_mesh *m = open ? tu_grid(5, 4) : tu_icosphere(1);
    tu_jitter(m, 0.0371 + 0.013 * i, 1000u + (uint64_t)i);
    return m;
}

static elsa_topology *topo_of(const elsa_mesh *m)
{
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &t), ELSA_OK);
    return t;
}

static void expect_ok(elsa_context *ctx, int rc)
{
    if (rc)
        print_message("unexpected error: %s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
}

/* Expects status and a message containing each non-NULL fragment. */
static void expect_error(elsa_context *ctx, int rc, int status, const char *a, const char *b)
{
    const char *msg = elsa_context_message(ctx);
    print_message("  expected error: %s\n", msg);
    assert_int_equal(rc, status);
    if (a)
        assert_non_null(strstr(msg, a));
    if (b)
        assert_non_null(strstr(msg, b));
}

/* Appends shapes i0..i1-1 of kind open to s, named shapeNN. */
static void append_shapes(elsa_context *ctx, elsa_store *s, int open, int i0, int i1,
                          const char *source)
{
    for (int i = i0; i < i1; i++) {
        elsa_mesh *m = shape(open, i);
        char name[32];
        snprintf(name, sizeof name, "shape%02d", i);
        expect_ok(ctx, elsa_store_append(ctx, s, name, m->X, source));
        elsa_mesh_free(&m);
    }
}

/* Writes a committed store of NSHAPES rows to path. */
static void make_store(const char *path, int open)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m0 = shape(open, 0);
    elsa_topology *t = topo_of(m0);
    elsa_store *s = NULL;
    expect_ok(ctx, elsa_store_create(ctx, path, t, NULL, &s));
    append_shapes(ctx, s, open, 0, NSHAPES, "made/by/test.obj");
    expect_ok(ctx, elsa_store_label_set(ctx, s, "parity", 0, "even"));
    expect_ok(ctx, elsa_store_label_set(ctx, s, "parity", 1, "odd"));
    expect_ok(ctx, elsa_store_label_set(ctx, s, "parity", 2, "even"));
    expect_ok(ctx, elsa_store_label_set(ctx, s, "parity", 4, "even"));
    expect_ok(ctx, elsa_store_provenance_set(ctx, s, "command", "test"));
    double v[3] = {2.385, -1.25, 7.5};
    int64_t d = 3;
    expect_ok(ctx, elsa_store_result_write(ctx, s, "mean", "lengths", 1, &d, v));
    expect_ok(ctx, elsa_store_commit(ctx, &s));
    assert_null(s);
    elsa_topology_free(&t);
    elsa_mesh_free(&m0);
    elsa_context_free(&ctx);
}

static int same_double(double a, double b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

/* Every row of the store at path equals the generated shapes. */
static void check_rows(elsa_context *ctx, const elsa_store *s, int open, int64_t n)
{
    const elsa_topology *t = elsa_store_topology(s);
    assert_int_equal(elsa_store_N(s), n);
    double *L = malloc(sizeof(double) * (size_t)t->E), *B = malloc(sizeof(double) * (size_t)t->E);
    double *L2 = malloc(sizeof(double) * (size_t)t->E), *B2 = malloc(sizeof(double) * (size_t)t->E);
    double *X = malloc(sizeof(double) * 3 * (size_t)t->V);
    for (int64_t i = 0; i < n; i++) {
        elsa_mesh *m = shape(open, (int)i);
        elsa_mesh_edge_lengths(t, m->X, L);
        elsa_mesh_bending_angles(t, m->X, B);
        expect_ok(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, i, L2));
        expect_ok(ctx, elsa_store_row(ctx, s, ELSA_STORE_BENDING, i, B2));
        expect_ok(ctx, elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, i, X));
        assert_memory_equal(L, L2, sizeof(double) * (size_t)t->E);
        assert_memory_equal(X, m->X, sizeof(double) * 3 * (size_t)t->V);
        for (int32_t e = 0; e < t->E; e++) {
            assert_true(same_double(B[e], B2[e]));
            assert_int_equal(isnan(B2[e]) != 0, !elsa_topology_edge_interior(t, e));
        }
        char name[ELSA_STORE_STRING_MAX], want[32];
        snprintf(want, sizeof want, "shape%02d", (int)i);
        expect_ok(ctx, elsa_store_row_name(ctx, s, i, name, sizeof name));
        assert_string_equal(name, want);
        int64_t row = -1;
        expect_ok(ctx, elsa_store_row_index(ctx, s, want, &row));
        assert_int_equal(row, i);
        elsa_mesh_free(&m);
    }
    free(L);
    free(B);
    free(L2);
    free(B2);
    free(X);
}

static void test_round_trip(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    for (int open = 0; open < 2; open++) {
        snprintf(path, sizeof path, "%s/space%d.h5", dir, open);
        make_store(path, open);
        assert_int_equal(elsa_store_probe(path), 1);
        elsa_context *ctx = elsa_context_alloc();
        elsa_store *s = NULL;
        expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
        elsa_mesh *m0 = shape(open, 0);
        elsa_topology *t = topo_of(m0);
        assert_int_equal(elsa_store_V(s), t->V);
        assert_int_equal(elsa_store_E(s), t->E);
        assert_int_equal(elsa_store_F(s), t->F);
        assert_memory_equal(elsa_store_topology(s)->edges, t->edges, 8 * (size_t)t->E);
        assert_int_equal(elsa_store_format_version(s), 1);
        check_rows(ctx, s, open, NSHAPES);
        /* a block of rows equals the single rows */
        double *blk = malloc(sizeof(double) * 3 * (size_t)t->E), *one = malloc(sizeof(double) * (size_t)t->E);
        expect_ok(ctx, elsa_store_rows(ctx, s, ELSA_STORE_LENGTHS, 1, 3, blk));
        for (int i = 0; i < 3; i++) {
            expect_ok(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, 1 + i, one));
            assert_memory_equal(blk + (size_t)i * (size_t)t->E, one, sizeof(double) * (size_t)t->E);
        }
        /* a column: edge 7 over all rows; a position column */
        double col[NSHAPES], pcol[NSHAPES];
        int32_t e = 7 % t->E;
        expect_ok(ctx, elsa_store_column(ctx, s, ELSA_STORE_LENGTHS, e, col));
        expect_ok(ctx, elsa_store_column(ctx, s, ELSA_STORE_POSITIONS, 3 * 2 + 1, pcol));
        for (int i = 0; i < NSHAPES; i++) {
            elsa_mesh *m = shape(open, i);
            expect_ok(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, i, one));
            assert_true(same_double(col[i], one[e]));
            assert_true(same_double(pcol[i], m->X[3 * 2 + 1]));
            elsa_mesh_free(&m);
        }
        /* the mesh of a row */
        elsa_mesh *back = NULL;
        expect_ok(ctx, elsa_store_row_mesh(ctx, s, 3, &back));
        elsa_mesh *m3 = shape(open, 3);
        assert_int_equal(elsa_mesh_same_connectivity(back, m3, NULL), 0);
        assert_memory_equal(back->X, m3->X, sizeof(double) * 3 * (size_t)m3->V);
        char src[ELSA_STORE_SOURCE_MAX];
        expect_ok(ctx, elsa_store_row_source(ctx, s, 3, src, sizeof src));
        assert_string_equal(src, "made/by/test.obj");
        /* bad requests */
        expect_error(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, NSHAPES, one), ELSA_EUSAGE,
                     "out of range", NULL);
        expect_error(ctx, elsa_store_column(ctx, s, ELSA_STORE_LENGTHS, t->E, col), ELSA_EUSAGE,
                     "out of range", NULL);
        int64_t row;
        expect_error(ctx, elsa_store_row_index(ctx, s, "nobody", &row), ELSA_EINPUT,
                     "no row named 'nobody'", NULL);
        expect_error(ctx, elsa_store_append(ctx, s, "x", m3->X, NULL), ELSA_EUSAGE, "read-only",
                     NULL);
        expect_error(ctx, elsa_store_commit(ctx, &s), ELSA_EUSAGE, "read-only", NULL);
        assert_null(s);
        elsa_mesh_free(&back);
        elsa_mesh_free(&m3);
        free(blk);
        free(one);
        elsa_topology_free(&t);
        elsa_mesh_free(&m0);
        elsa_context_free(&ctx);
    }
    tu_rmdir_all(dir);
}

/* Column stripes read straight from the file equal the rows HDF5 reads, for
 * chunks of one and of three rows, unordered selections, positions, and a
 * store still being written; a deflated store and bad ranges are refused. */
static void stripes_equal_rows(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which)
{
    const int64_t rows[4] = {3, 0, 4, 1}, W = elsa_store_row_width(s, which);
    elsa_store_stripes *r = NULL;
    expect_ok(ctx, elsa_store_stripes_alloc(ctx, s, which, rows, 4, &r));
    double *want = malloc(sizeof(double) * (size_t)W), *got = malloc(sizeof(double) * 4 * 7);
    const int64_t c0 = W / 3;
    expect_ok(ctx, elsa_store_stripes_read(ctx, r, 0, 4, c0, 7, got));
    for (int i = 0; i < 4; i++) {
        expect_ok(ctx, elsa_store_row(ctx, s, which, rows[i], want));
        for (int j = 0; j < 7; j++)
            assert_true(same_double(got[i * 7 + j], want[c0 + j]));
    }
    double *all = malloc(sizeof(double) * (size_t)W);
    expect_ok(ctx, elsa_store_stripes_read(ctx, r, 2, 1, 0, W, all)); /* a whole row */
    expect_ok(ctx, elsa_store_row(ctx, s, which, rows[2], want));
    assert_memory_equal(all, want, sizeof(double) * (size_t)W);
    expect_error(ctx, elsa_store_stripes_read(ctx, r, 3, 2, 0, 1, got), ELSA_EUSAGE,
                 "out of range", NULL);
    expect_error(ctx, elsa_store_stripes_read(ctx, r, 0, 1, W - 3, 7, got), ELSA_EUSAGE,
                 "out of range", NULL);
    elsa_store_stripes_free(&r);
    elsa_store_stripes_free(&r); /* NULL-safe */
    free(want);
    free(got);
    free(all);
}

static void test_stripes(void **state)
{
    (void)state;
    char dir[256], path[300];
    tu_tmpdir(dir, sizeof dir);
    elsa_context *ctx = elsa_context_alloc();
    for (int chunk = 1; chunk <= 3; chunk += 2) {
        elsa_mesh *m0 = shape(1, 0); /* open: boundary edges have NaN bending */
        elsa_topology *t = topo_of(m0);
        elsa_store_options o = elsa_store_options_default();
        o.chunk_rows = chunk;
        snprintf(path, sizeof path, "%s/stripes%d.h5", dir, chunk);
        elsa_store *s = NULL;
        expect_ok(ctx, elsa_store_create(ctx, path, t, &o, &s));
        append_shapes(ctx, s, 1, 0, NSHAPES, NULL);
        stripes_equal_rows(ctx, s, ELSA_STORE_LENGTHS); /* not committed: flushed first */
        expect_ok(ctx, elsa_store_commit(ctx, &s));
        expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
        assert_int_equal(elsa_store_stripes_plain(s, ELSA_STORE_BENDING), 1);
        stripes_equal_rows(ctx, s, ELSA_STORE_LENGTHS);
        stripes_equal_rows(ctx, s, ELSA_STORE_BENDING); /* NaN on boundary edges too */
        stripes_equal_rows(ctx, s, ELSA_STORE_POSITIONS);
        const int64_t bad[2] = {1, NSHAPES};
        elsa_store_stripes *r = NULL;
        expect_error(ctx, elsa_store_stripes_alloc(ctx, s, ELSA_STORE_LENGTHS, bad, 2, &r),
                     ELSA_EUSAGE, "row 5 is out of range", NULL);
        assert_null(r);
        elsa_store_close(&s);
        elsa_topology_free(&t);
        elsa_mesh_free(&m0);
    }
    /* deflated: not plain bytes */
    elsa_mesh *m0 = shape(0, 0);
    elsa_topology *t = topo_of(m0);
    elsa_store_options o = elsa_store_options_default();
    o.deflate = 4;
    snprintf(path, sizeof path, "%s/deflated.h5", dir);
    elsa_store *s = NULL;
    expect_ok(ctx, elsa_store_create(ctx, path, t, &o, &s));
    expect_ok(ctx, elsa_store_append(ctx, s, "shape00", m0->X, NULL));
    const int64_t one = 0;
    assert_int_equal(elsa_store_stripes_plain(s, ELSA_STORE_LENGTHS), 0);
    elsa_store_stripes *r = NULL;
    expect_error(ctx, elsa_store_stripes_alloc(ctx, s, ELSA_STORE_LENGTHS, &one, 1, &r),
                 ELSA_EUSAGE, "deflated.h5", "not plain bytes");
    assert_null(r);
    elsa_store_close(&s);
    elsa_topology_free(&t);
    elsa_mesh_free(&m0);
    elsa_context_free(&ctx);
}

/* HDF5's own whole-buffer Fletcher-32 (exported by libhdf5, not declared
 * in its public headers): the reference for the piecewise sums. */
uint32_t H5_checksum_fletcher32(const void *data, size_t len);

/* Piecewise sums equal HDF5's checksum: random buffers of up to 128 KiB (many
 * blocks of the vectorised loop and every tail length), cut into random
 * pieces added in reverse order; all-zero data; words of 0xffff (sums that
 * are 0 modulo 65535 but not zero). */
static void test_fletcher(void **state)
{
    (void)state;
    const size_t cap = 128 * 1024;
    uint8_t *buf = malloc(cap);
    uint64_t seed = 12345;
    for (size_t i = 0; i < cap; i++) {
        seed = seed * 6364136223846793005u + 1442695040888963407u;
        buf[i] = (uint8_t)(seed >> 56);
    }
    for (int trial = 0; trial < 300; trial++) {
        size_t len = trial < 70 ? (size_t)(2 * trial) : 2 * (1 + (size_t)(seed >> 40) % (cap / 2));
        seed = seed * 6364136223846793005u + 1442695040888963407u;
        size_t cut[64], nc = 0, o = 0;
        while (o < len && nc < 63) { /* piece boundaries, then add back to front */
            cut[nc++] = o;
            seed = seed * 6364136223846793005u + 1442695040888963407u;
            o += 2 * (1 + (size_t)(seed >> 40) % 12000);
        }
        cut[nc] = len;
        store_fletcher f = {0, 0, 0};
        for (size_t c = nc; c-- > 0;) {
            size_t end = cut[c + 1] < len ? cut[c + 1] : len;
            store_fletcher_add(&f, buf + cut[c], end - cut[c], cut[c], len);
        }
        assert_int_equal(store_fletcher_value(&f), H5_checksum_fletcher32(buf, len));
    }
    for (int fill = 0; fill <= 0xff; fill += 0xff) {
        memset(buf, fill, 65535 * 2);
        for (size_t len = 2; len <= 65535 * 2; len = len * 3 + 2) {
            store_fletcher f = {0, 0, 0};
            store_fletcher_add(&f, buf, len, 0, len);
            assert_int_equal(store_fletcher_value(&f), H5_checksum_fletcher32(buf, len));
        }
        store_fletcher f = {0, 0, 0}; /* 65535 words of 0xffff: both sums 0 mod 65535 */
        store_fletcher_add(&f, buf, 65535 * 2, 0, 65535 * 2);
        assert_int_equal(store_fletcher_value(&f), H5_checksum_fletcher32(buf, 65535 * 2));
    }
    free(buf);
}

/* Stripes read left to right verify every row's Fletcher-32 sum against the
 * one HDF5 stored (rows of 1,920 and 1,926 doubles: several blocks of the
 * vectorised sum, pieces at odd offsets); one flipped bit in the file is
 * caught and named; chunks of three rows cannot be verified. */
static void verify_all(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which, int *bad)
{
    const int64_t rows[4] = {3, 0, 4, 1}, W = elsa_store_row_width(s, which);
    elsa_store_stripes *r = NULL;
    expect_ok(ctx, elsa_store_stripes_alloc(ctx, s, which, rows, 4, &r));
    assert_int_equal(elsa_store_stripes_verifies(r), 1);
    assert_int_equal(elsa_store_stripes_unverified(r), 4);
    double *got = malloc(sizeof(double) * 4 * 1001);
    int rc = ELSA_OK;
    for (int64_t c0 = 0; c0 < W && !rc; c0 += 1001) {
        int64_t w = W - c0 < 1001 ? W - c0 : 1001;
        rc = elsa_store_stripes_read_verified(ctx, r, 0, 4, c0, w, got);
        if (!rc && c0 == 0) /* a piece read twice is summed once */
            rc = elsa_store_stripes_read_verified(ctx, r, 0, 4, 0, w, got);
    }
    if (bad) {
        expect_error(ctx, rc, ELSA_EINPUT, "checksum mismatch", "the file is damaged");
        *bad = 1;
    } else {
        expect_ok(ctx, rc);
        assert_int_equal(elsa_store_stripes_unverified(r), 0);
    }
    free(got);
    elsa_store_stripes_free(&r);
}

static void test_stripes_verified(void **state)
{
    (void)state;
    char dir[256], path[300];
    tu_tmpdir(dir, sizeof dir);
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_icosphere(3);
    elsa_topology *t = topo_of(m);
    elsa_store_options o = elsa_store_options_default();
    snprintf(path, sizeof path, "%s/verified.h5", dir);
    elsa_store *s = NULL;
    expect_ok(ctx, elsa_store_create(ctx, path, t, &o, &s));
    double *row2 = malloc(sizeof(double) * (size_t)elsa_store_E(s));
    for (int i = 0; i < NSHAPES; i++) {
        elsa_mesh *mi = tu_icosphere(3);
        tu_jitter(mi, 0.01 + 0.003 * i, 77u + (uint64_t)i);
        char name[32];
        snprintf(name, sizeof name, "shape%02d", i);
        expect_ok(ctx, elsa_store_append(ctx, s, name, mi->X, NULL));
        elsa_mesh_free(&mi);
    }
    verify_all(ctx, s, ELSA_STORE_LENGTHS, NULL); /* not committed yet */
    expect_ok(ctx, elsa_store_commit(ctx, &s));
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    verify_all(ctx, s, ELSA_STORE_LENGTHS, NULL);
    verify_all(ctx, s, ELSA_STORE_BENDING, NULL);
    verify_all(ctx, s, ELSA_STORE_POSITIONS, NULL);
    expect_ok(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, 4, row2));
    elsa_store_close(&s);

    /* flip the lowest bit of length 100 of row 4 (selected row 2) */
    tu_flip_double_bit(path, row2[100]);
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    expect_error(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, 4, row2), ELSA_EINPUT,
                 "Fletcher32", NULL); /* HDF5 agrees */
    int bad = 0;
    verify_all(ctx, s, ELSA_STORE_LENGTHS, &bad);
    assert_non_null(strstr(elsa_context_message(ctx), "/shapes/lengths: row 4: checksum"));
    verify_all(ctx, s, ELSA_STORE_BENDING, NULL); /* the other matrices are intact */
    elsa_store_close(&s);

    /* chunks of three rows: nothing verified */
    o.chunk_rows = 3;
    snprintf(path, sizeof path, "%s/chunk3.h5", dir);
    expect_ok(ctx, elsa_store_create(ctx, path, t, &o, &s));
    expect_ok(ctx, elsa_store_append(ctx, s, "shape00", m->X, NULL));
    const int64_t one = 0;
    elsa_store_stripes *r = NULL;
    expect_ok(ctx, elsa_store_stripes_alloc(ctx, s, ELSA_STORE_LENGTHS, &one, 1, &r));
    assert_int_equal(elsa_store_stripes_verifies(r), 0);
    assert_int_equal(elsa_store_stripes_unverified(r), 1);
    expect_ok(ctx, elsa_store_stripes_read_verified(ctx, r, 0, 1, 0, elsa_store_E(s), row2));
    assert_int_equal(elsa_store_stripes_unverified(r), 1);
    elsa_store_stripes_free(&r);
    elsa_store_close(&s);
    free(row2);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

static void test_labels(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    make_store(path, 0);
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    int64_t nk = 0;
    expect_ok(ctx, elsa_store_child_count(ctx, s, "/shapes/labels", &nk));
    assert_int_equal(nk, 1);
    char key[ELSA_STORE_STRING_MAX], val[ELSA_STORE_STRING_MAX];
    expect_ok(ctx, elsa_store_child_name(ctx, s, "/shapes/labels", 0, key, sizeof key));
    assert_string_equal(key, "parity");
    expect_ok(ctx, elsa_store_label_get(ctx, s, "parity", 1, val, sizeof val));
    assert_string_equal(val, "odd");
    expect_ok(ctx, elsa_store_label_get(ctx, s, "parity", 3, val, sizeof val));
    assert_string_equal(val, "");
    elsa_store_label_values *v = NULL;
    expect_ok(ctx, elsa_store_label_values_alloc(ctx, s, "parity", &v));
    assert_int_equal(v->n, 3);
    assert_string_equal(v->value[0], "");
    assert_int_equal(v->count[0], 1);
    assert_string_equal(v->value[1], "even");
    assert_int_equal(v->count[1], 3);
    assert_string_equal(v->value[2], "odd");
    assert_int_equal(v->count[2], 1);
    elsa_store_label_values_free(&v);
    assert_null(v);
    expect_error(ctx, elsa_store_label_get(ctx, s, "colour", 0, val, sizeof val), ELSA_EINPUT,
                 "no label 'colour'", NULL);
    elsa_store_close(&s);
    /* an update adds a key: old rows get "" */
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &s));
    expect_ok(ctx, elsa_store_label_set(ctx, s, "colour", 2, "teal"));
    expect_error(ctx, elsa_store_label_set(ctx, s, "a/b", 2, "x"), ELSA_EUSAGE, "'/'", NULL);
    expect_ok(ctx, elsa_store_commit(ctx, &s));
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    expect_ok(ctx, elsa_store_label_values_alloc(ctx, s, "colour", &v));
    assert_int_equal(v->n, 2);
    assert_string_equal(v->value[1], "teal");
    assert_int_equal(v->count[0], NSHAPES - 1);
    elsa_store_label_values_free(&v);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

static void test_label_csv(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/labels.csv", dir);
    elsa_context *ctx = elsa_context_alloc();
    elsa_store_label_table *t = NULL;
    tu_write_file(path, "\xef\xbb\xbfname,expression,subject\r\nneutral,neutral,s01\r\n\r\n"
                        "\"smile,wide\",\"hap\"\"py\",s02\n");
    expect_ok(ctx, elsa_store_label_table_read(ctx, path, &t));
    assert_int_equal(t->n_keys, 2);
    assert_string_equal(t->keys[1], "subject");
    assert_int_equal(t->n_rows, 2);
    assert_string_equal(t->names[1], "smile,wide");
    assert_string_equal(t->values[2], "hap\"py");
    assert_int_equal(t->lines[1], 4);
    elsa_store_label_table_free(&t);
    assert_null(t);
    static const struct {
        const char *text, *a, *b;
    } bad[] = {
        {"", "empty", NULL},
        {"file,expression\na,b\n", "line 1", "'name'"},
        {"name\na\n", "no label columns", NULL},
        {"name,x,x\na,b,c\n", "line 1", "twice"},
        {"name,x\na,1\nb,2,3\n", "line 3", "3 fields"},
        {"name,x\na,1\nb\n", "line 3", "1 fields"},
        {"name,x\na,1\nb,2\na,3\n", "line 4", "repeats line 2"},
        {"name,x\n,1\n", "line 2", "empty name"},
        {"name,x\na,\"1\n", "line 2", "unterminated"},
        {"name,a/b\nx,1\n", "line 1", "column 2"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        tu_write_file(path, bad[i].text);
        expect_error(ctx, elsa_store_label_table_read(ctx, path, &t), ELSA_EINPUT, bad[i].a,
                     bad[i].b);
        assert_null(t);
        assert_non_null(strstr(elsa_context_message(ctx), "labels.csv"));
    }
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

static void test_results(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    make_store(path, 1);
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &s));
    enum { R = 7, C = 13 };
    double M[R * C], back[R * C], row[C];
    for (int i = 0; i < R * C; i++)
        M[i] = sin(2.385 * i) * 1e3 + i;
    int64_t dims[2] = {R, C};
    expect_ok(ctx, elsa_store_result_write(ctx, s, "pca", "modes", 2, dims, M));
    expect_ok(ctx, elsa_store_attr_set(ctx, s, "/results/pca", "method", "svd of centred rows"));
    expect_ok(ctx, elsa_store_attr_set_double(ctx, s, "/results/pca", "explained", 0.8125));
    expect_ok(ctx, elsa_store_attr_set(ctx, s, "/results/pca/modes", "layout", "k x E"));
    /* streamed rows */
    int64_t d3[3] = {4, 2, 3};
    expect_ok(ctx, elsa_store_result_create(ctx, s, "big", "cube", 3, d3));
    for (int r = 0; r < 4; r++) {
        double v[6];
        for (int j = 0; j < 6; j++)
            v[j] = 10.0 * r + j + 0.5;
        expect_ok(ctx, elsa_store_result_write_rows(ctx, s, "big", "cube", r, 1, v));
    }
    /* replacing a dataset */
    int64_t d1 = 2;
    double two[2] = {1.5, 2.5};
    expect_ok(ctx, elsa_store_result_write(ctx, s, "mean", "lengths", 1, &d1, two));
    expect_error(ctx, elsa_store_attr_set(ctx, s, "/shapes/lengths", "x", "y"), ELSA_EUSAGE,
                 "only under", NULL);
    expect_error(ctx, elsa_store_result_write(ctx, s, "a/b", "x", 1, &d1, two), ELSA_EUSAGE,
                 "'/'", NULL);
    expect_ok(ctx, elsa_store_commit(ctx, &s));

    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    int rank = 0;
    int64_t got[ELSA_STORE_MAX_RANK];
    expect_ok(ctx, elsa_store_result_dims(ctx, s, "pca", "modes", &rank, got));
    assert_int_equal(rank, 2);
    assert_int_equal(got[0], R);
    assert_int_equal(got[1], C);
    expect_ok(ctx, elsa_store_result_read(ctx, s, "pca", "modes", back, R * C));
    assert_memory_equal(back, M, sizeof M);
    expect_ok(ctx, elsa_store_result_read_rows(ctx, s, "pca", "modes", 5, 1, row));
    assert_memory_equal(row, M + 5 * C, sizeof row);
    expect_error(ctx, elsa_store_result_read(ctx, s, "pca", "modes", back, R * C - 1),
                 ELSA_EUSAGE, "buffer", NULL);
    char text[256];
    double x = 0;
    expect_ok(ctx, elsa_store_attr_get(ctx, s, "/results/pca", "method", text, sizeof text));
    assert_string_equal(text, "svd of centred rows");
    expect_ok(ctx, elsa_store_attr_get_double(ctx, s, "/results/pca", "explained", &x));
    assert_true(x == 0.8125);
    expect_ok(ctx, elsa_store_attr_get(ctx, s, "/results/pca/modes", "layout", text, sizeof text));
    assert_string_equal(text, "k x E");
    double cube[24];
    expect_ok(ctx, elsa_store_result_read(ctx, s, "big", "cube", cube, 24));
    assert_true(cube[23] == 35.5 && cube[6] == 10.5);
    double m2[2];
    expect_ok(ctx, elsa_store_result_read(ctx, s, "mean", "lengths", m2, 2));
    assert_true(m2[0] == 1.5 && m2[1] == 2.5);
    int64_t n = 0;
    expect_ok(ctx, elsa_store_child_count(ctx, s, "/results", &n));
    assert_int_equal(n, 3);
    expect_ok(ctx, elsa_store_child_name(ctx, s, "/results", 0, text, sizeof text));
    assert_string_equal(text, "big");
    expect_ok(ctx, elsa_store_attr_count(ctx, s, "/results/pca", &n));
    assert_int_equal(n, 2);
    assert_int_equal(elsa_store_path_kind(s, "/results/pca"), 1);
    assert_int_equal(elsa_store_path_kind(s, "/results/pca/modes"), 2);
    assert_int_equal(elsa_store_path_kind(s, "/results/nope/x"), 0);
    expect_error(ctx, elsa_store_result_dims(ctx, s, "nope", "x", &rank, got), ELSA_EINPUT,
                 "no result", NULL);
    /* provenance: creation plus one update group */
    expect_ok(ctx, elsa_store_attr_get(ctx, s, "/provenance", "command", text, sizeof text));
    assert_string_equal(text, "test");
    expect_ok(ctx, elsa_store_attr_get(ctx, s, "/provenance/update_001", "operation", text,
                                       sizeof text));
    assert_string_equal(text, "update");
    expect_ok(ctx, elsa_store_attr_get(ctx, s, "/provenance/update_001", "rows_after", text,
                                       sizeof text));
    assert_string_equal(text, "5");
    check_rows(ctx, s, 1, NSHAPES);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

static void copy_file(const char *from, const char *to, long limit)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    assert_non_null(a);
    assert_non_null(b);
    char buf[65536];
    size_t n;
    long total = 0;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0) {
        if (limit >= 0 && total + (long)n > limit)
            n = (size_t)(limit - total);
        assert_int_equal(fwrite(buf, 1, n, b), n);
        total += (long)n;
        if (limit >= 0 && total >= limit)
            break;
    }
    fclose(a);
    assert_int_equal(fclose(b), 0);
}

static long file_size(const char *path)
{
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    return (long)st.st_size;
}

/* Opens path and reads everything; returns the status (0 when all read),
 * and with ok_data set whether every value equals the reference store's. */
static int read_everything(elsa_context *ctx, const char *path, const char *ref, int *ok_data)
{
    elsa_store *s = NULL, *r = NULL;
    *ok_data = 0;
    int rc = elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s);
    if (rc)
        return rc;
    elsa_context *c2 = elsa_context_alloc();
    expect_ok(c2, elsa_store_open(c2, ref, ELSA_STORE_READ, NULL, &r));
    int same = elsa_store_N(s) == elsa_store_N(r) && elsa_store_V(s) == elsa_store_V(r) &&
               elsa_store_E(s) == elsa_store_E(r);
    int64_t w = 3 * (int64_t)elsa_store_V(r) + 2 * (int64_t)elsa_store_E(r);
    double *a = malloc(sizeof(double) * (size_t)w), *b = malloc(sizeof(double) * (size_t)w);
    for (int64_t i = 0; same && !rc && i < elsa_store_N(r); i++) {
        for (int k = 0; k < 3 && !rc; k++) {
            rc = elsa_store_row(ctx, s, (elsa_store_matrix)k, i, a);
            expect_ok(c2, elsa_store_row(c2, r, (elsa_store_matrix)k, i, b));
            int64_t n = elsa_store_row_width(r, (elsa_store_matrix)k);
            for (int64_t j = 0; !rc && j < n; j++)
                same &= same_double(a[j], b[j]);
        }
        char n1[ELSA_STORE_STRING_MAX], n2[ELSA_STORE_STRING_MAX];
        if (!rc)
            rc = elsa_store_row_name(ctx, s, i, n1, sizeof n1);
        if (!rc) {
            expect_ok(c2, elsa_store_row_name(c2, r, i, n2, sizeof n2));
            same &= !strcmp(n1, n2);
        }
        if (!rc)
            rc = elsa_store_label_get(ctx, s, "parity", i, n1, sizeof n1);
        if (!rc) {
            expect_ok(c2, elsa_store_label_get(c2, r, "parity", i, n2, sizeof n2));
            same &= !strcmp(n1, n2);
        }
        if (!rc)
            rc = elsa_store_row_source(ctx, s, i, n1, sizeof n1);
    }
    double m[3];
    if (!rc)
        rc = elsa_store_result_read(ctx, s, "mean", "lengths", m, 3);
    if (!rc)
        same &= m[0] == 2.385 && m[2] == 7.5;
    free(a);
    free(b);
    elsa_store_close(&s);
    elsa_store_close(&r);
    elsa_context_free(&c2);
    *ok_data = same;
    return rc;
}

/* Runs read_everything (or only the open, when ref is NULL) in a child
 * process: HDF5 1.10 keeps internal state (reported at exit as "infinite
 * loop closing library" and leaked blocks) after failing on some corrupted
 * files, and a crash on bad input must show as a failure, not kill the
 * test.  Returns 0 read and identical, 1 read but different, 2 refused with
 * a message naming name, 3 refused without it. */
static int isolated_read(const char *path, const char *ref, const char *name)
{
    fflush(stdout);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        elsa_context *c = elsa_context_alloc();
        int same = 0, rc;
        if (ref)
            rc = read_everything(c, path, ref, &same);
        else {
            elsa_store *s = NULL;
            rc = elsa_store_open(c, path, ELSA_STORE_READ, NULL, &s);
            same = 1;
            elsa_store_close(&s);
        }
        if (rc)
            printf("  refused: %s\n", elsa_context_message(c));
        fflush(stdout);
        int named = rc && (rc == ELSA_EINPUT || rc == ELSA_EIO) &&
                    strstr(elsa_context_message(c), name) != NULL;
        _exit(rc ? (named ? 2 : 3) : same ? 0 : 1);
    }
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    if (!WIFEXITED(status))
        print_message("  reading %s crashed (signal %d)\n", path, WTERMSIG(status));
    assert_true(WIFEXITED(status));
    return WEXITSTATUS(status);
}

static void test_refusals(void **state)
{
    (void)state;
    char dir[512], path[600], other[600];
    tu_tmpdir(dir, sizeof dir);
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    /* missing, a folder, not HDF5 */
    snprintf(path, sizeof path, "%s/missing.h5", dir);
    expect_error(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_EIO,
                 "missing.h5", "No such file");
    expect_error(ctx, elsa_store_open(ctx, dir, ELSA_STORE_READ, NULL, &s), ELSA_EINPUT,
                 "folder", NULL);
    snprintf(path, sizeof path, "%s/text.h5", dir);
    tu_write_file(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_error(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_EINPUT,
                 "text.h5", "not an HDF5 file");
    assert_int_equal(elsa_store_probe(path), 0);
    /* HDF5 but not a store */
    snprintf(path, sizeof path, "%s/plain.h5", dir);
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(f >= 0);
    hsize_t n = 4;
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(f, "data", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(f);
    expect_error(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_EINPUT,
                 "plain.h5", "not an elsa shape-space store");
    /* a store from a newer elsa */
    snprintf(path, sizeof path, "%s/space.h5", dir);
    make_store(path, 0);
    snprintf(other, sizeof other, "%s/v2.h5", dir);
    copy_file(path, other, -1);
    f = H5Fopen(other, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t a = H5Aopen_by_name(f, "/", "format_version", H5P_DEFAULT, H5P_DEFAULT);
    long long two = 2;
    assert_true(H5Awrite(a, H5T_NATIVE_LLONG, &two) >= 0);
    H5Aclose(a);
    H5Fclose(f);
    expect_error(ctx, elsa_store_open(ctx, other, ELSA_STORE_READ, NULL, &s), ELSA_EINPUT,
                 "format version 2 is newer", "upgrade");
    expect_error(ctx, elsa_store_open(ctx, other, ELSA_STORE_UPDATE, NULL, &s), ELSA_EINPUT,
                 "format version 2 is newer", NULL);
    /* truncated copies, from the signature to one byte short */
    long size = file_size(path);
    snprintf(other, sizeof other, "%s/cut.h5", dir);
    long cuts[] = {0, 7, 100, 512, 2048, size / 3, size / 2, size - 4096, size - 1};
    for (size_t i = 0; i < sizeof cuts / sizeof *cuts; i++) {
        if (cuts[i] < 0 || cuts[i] >= size)
            continue;
        copy_file(path, other, cuts[i]);
        print_message("  cut at %ld of %ld:\n", cuts[i], size);
        assert_int_equal(isolated_read(other, NULL, "cut.h5"), 2);
    }
    /* corrupted byte ranges: every read either fails with a message or gives
     * exactly the original data; never a crash, never silent damage */
    snprintf(other, sizeof other, "%s/bad.h5", dir);
    uint64_t seed = 99;
    int refused = 0, harmless = 0;
    for (int trial = 0; trial < 60; trial++) {
        copy_file(path, other, -1);
        long at = trial < 30 ? (long)(elsa_splitmix64_uniform(&seed) * (double)size)
                             : (long)(size * (trial - 30) / 30.0);
        int len = 1 + (int)(elsa_splitmix64_uniform(&seed) * 16);
        int fd = open(other, O_WRONLY);
        assert_true(fd >= 0);
        unsigned char junk[16];
        for (int k = 0; k < 16; k++)
            junk[k] = (unsigned char)(elsa_splitmix64_uniform(&seed) * 256);
        assert_true(pwrite(fd, junk, (size_t)len, at) >= 0);
        close(fd);
        int r = isolated_read(other, path, "bad.h5");
        if (r == 1)
            print_message("  silent damage at %ld (+%d)\n", at, len);
        assert_true(r == 0 || r == 2);
        refused += r == 2;
        harmless += r == 0;
    }
    print_message("  corruption: %d refused, %d harmless of 60\n", refused, harmless);
    assert_true(refused > 0);
    /* corrupting the middle of the data chunks is always caught */
    copy_file(path, other, -1);
    {
        int fd = open(other, O_WRONLY);
        unsigned char junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
        for (long at = size / 2; at < size / 2 + 4096; at += 512)
            assert_true(pwrite(fd, junk, 8, at) == 8);
        close(fd);
        assert_int_equal(isolated_read(other, path, "bad.h5"), 2);
    }
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

static void test_connectivity(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m0 = shape(0, 0);
    elsa_topology *t = topo_of(m0);
    elsa_store *s = NULL;
    expect_ok(ctx, elsa_store_create(ctx, path, t, NULL, &s));
    expect_ok(ctx, elsa_store_append_mesh(ctx, s, "a", m0, "a.obj", 0, NULL));
    expect_error(ctx, elsa_store_append_mesh(ctx, s, "a", m0, "a.obj", 0, NULL), ELSA_EINPUT,
                 "already used by row 0", NULL);
    /* face 3 rotated */
    elsa_mesh *m = shape(0, 1);
    int32_t *f3 = m->faces + 9, x = f3[0];
    f3[0] = f3[1];
    f3[1] = f3[2];
    f3[2] = x;
    expect_error(ctx, elsa_store_append_mesh(ctx, s, "b", m, "b.obj", 0, NULL), ELSA_EINPUT,
                 "face 3 is", "another corner");
    /* faces 4 and 5 swapped, face 6 reversed */
    int32_t tmp[3];
    memcpy(tmp, m->faces + 12, sizeof tmp);
    memcpy(m->faces + 12, m->faces + 15, sizeof tmp);
    memcpy(m->faces + 15, tmp, sizeof tmp);
    x = m->faces[18];
    m->faces[18] = m->faces[19];
    m->faces[19] = x;
    f3[0] = m0->faces[9];
    f3[1] = m0->faces[10];
    f3[2] = m0->faces[11];
    expect_error(ctx, elsa_store_append_mesh(ctx, s, "b", m, "b.obj", 0, NULL), ELSA_EINPUT,
                 "face 4 is", "another index");
    elsa_store_match mt;
    f3[0] = m0->faces[10]; /* rotate 3 again */
    f3[1] = m0->faces[11];
    f3[2] = m0->faces[9];
    expect_ok(ctx, elsa_store_append_mesh(ctx, s, "b", m, "b.obj", 1, &mt));
    assert_int_equal(mt.moved, 2);
    assert_int_equal(mt.rotated, 1);
    assert_int_equal(mt.reversed, 1);
    /* the reordered row is stored with the template's faces: same lengths */
    double *L = malloc(sizeof(double) * (size_t)t->E), *L2 = malloc(sizeof(double) * (size_t)t->E);
    elsa_mesh_edge_lengths(t, m->X, L);
    /* another connectivity: a face with a vertex of another face */
    elsa_mesh *c = shape(0, 2);
    c->faces[0] = (c->faces[0] + 7) % c->V;
    if (c->faces[0] == c->faces[1] || c->faces[0] == c->faces[2])
        c->faces[0] = (c->faces[0] + 1) % c->V;
    expect_error(ctx, elsa_store_append_mesh(ctx, s, "c", c, "c.obj", 0, NULL), ELSA_EINPUT,
                 "face 0 is", NULL);
    expect_error(ctx, elsa_store_append_mesh(ctx, s, "c", c, "c.obj", 1, NULL), ELSA_EINPUT,
                 "face 0", "not a triangle of the template");
    elsa_mesh *g = tu_grid(3, 3);
    expect_error(ctx, elsa_store_append_mesh(ctx, s, "g", g, "g.obj", 1, NULL), ELSA_EINPUT,
                 "another connectivity", "has V");
    /* non-finite positions */
    elsa_mesh *nanm = shape(0, 3);
    nanm->X[4] = NAN;
    expect_error(ctx, elsa_store_append(ctx, s, "n", nanm->X, NULL), ELSA_EINPUT, "vertex 1",
                 NULL);
    expect_ok(ctx, elsa_store_commit(ctx, &s));
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    assert_int_equal(elsa_store_N(s), 2);
    expect_ok(ctx, elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, 1, L2));
    assert_memory_equal(L, L2, sizeof(double) * (size_t)t->E);
    elsa_store_close(&s);
    /* a non-manifold template is refused by the topology */
    free(L);
    free(L2);
    elsa_mesh_free(&nanm);
    elsa_mesh_free(&g);
    elsa_mesh_free(&c);
    elsa_mesh_free(&m);
    elsa_topology_free(&t);
    elsa_mesh_free(&m0);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

static int count_temporaries(const char *dir)
{
    char cmd[700];
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -c elsa-tmp", dir);
    FILE *p = popen(cmd, "r");
    int n = -1;
    assert_non_null(p);
    assert_int_equal(fscanf(p, "%d", &n), 1);
    pclose(p);
    return n;
}

static void test_append(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    make_store(path, 0);
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL, *r = NULL;
    /* an update, abandoned: nothing changes, no temporary file stays */
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &s));
    elsa_mesh *m = shape(0, 5);
    expect_ok(ctx, elsa_store_append(ctx, s, "shape05", m->X, NULL));
    assert_int_equal(count_temporaries(dir), 1);
    /* a second updater is refused while the first runs; readers are not */
    elsa_store *s2 = NULL;
    expect_error(ctx, elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &s2), ELSA_EIO,
                 "another elsa process", NULL);
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &r));
    assert_int_equal(elsa_store_N(r), NSHAPES);
    elsa_store_close(&s);
    assert_null(s);
    assert_int_equal(count_temporaries(dir), 0);
    /* the reader keeps the old rows across a commit */
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &s));
    assert_int_equal(elsa_store_N(s), NSHAPES);
    append_shapes(ctx, s, 0, NSHAPES, NSHAPES + 3, NULL);
    expect_error(ctx, elsa_store_append(ctx, s, "shape01", m->X, NULL), ELSA_EINPUT,
                 "already used by row 1", NULL);
    expect_ok(ctx, elsa_store_label_set(ctx, s, "parity", NSHAPES + 1, "odd"));
    expect_ok(ctx, elsa_store_commit(ctx, &s));
    assert_int_equal(count_temporaries(dir), 0);
    check_rows(ctx, r, 0, NSHAPES);
    elsa_store_close(&r);
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &r));
    check_rows(ctx, r, 0, NSHAPES + 3);
    elsa_store_label_values *v = NULL;
    expect_ok(ctx, elsa_store_label_values_alloc(ctx, r, "parity", &v));
    assert_int_equal(v->n, 3);
    assert_int_equal(v->count[0], 3); /* "" : row 3 and the new rows 5, 7 */
    assert_int_equal(v->count[2], 2); /* odd */
    elsa_store_label_values_free(&v);
    elsa_store_close(&r);
    /* creating over an existing file needs overwrite */
    elsa_topology *t = topo_of(m);
    expect_error(ctx, elsa_store_create(ctx, path, t, NULL, &s), ELSA_EUSAGE, "exists", NULL);
    elsa_store_options o = elsa_store_options_default();
    o.deflate = 12;
    expect_error(ctx, elsa_store_open(ctx, path, ELSA_STORE_UPDATE, &o, &s), ELSA_EUSAGE,
                 "deflate", NULL);
    assert_int_equal(count_temporaries(dir), 0);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

/* Which texts a store takes as row names and label values. */
static void test_text_valid(void **state)
{
    (void)state;
    assert_true(elsa_store_text_valid("s0001_neutral", 1));
    assert_true(elsa_store_text_valid("caf\xc3\xa9 \xe6\x97\xa5 \xf0\x9f\x98\x80", 1));
    assert_false(elsa_store_text_valid("", 1));
    assert_true(elsa_store_text_valid("", 0));
    assert_false(elsa_store_text_valid("\xff\xfe", 1));         /* not UTF-8 */
    assert_false(elsa_store_text_valid("\xc0\x80", 0));         /* overlong NUL */
    assert_false(elsa_store_text_valid("\xe0\x80\xaf", 0));     /* overlong '/' */
    assert_false(elsa_store_text_valid("\xed\xa0\x80", 0));     /* a surrogate */
    assert_false(elsa_store_text_valid("\xf4\x90\x80\x80", 0)); /* above U+10FFFF */
    assert_false(elsa_store_text_valid("\xe6\x97", 0));         /* cut short */
    assert_false(elsa_store_text_valid("a\nb", 1));              /* names: no controls */
    assert_true(elsa_store_text_valid("a\nb", 0));               /* labels may hold them */
    assert_false(elsa_store_text_valid("a\x7f", 1));
    char longer[300];
    memset(longer, 'x', sizeof longer - 1);
    longer[sizeof longer - 1] = '\0';
    assert_false(elsa_store_text_valid(longer, 0));
    /* append refuses such a name */
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/t.h5", dir);
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = shape(0, 0);
    elsa_topology *t = topo_of(m);
    elsa_store *st = NULL;
    expect_ok(ctx, elsa_store_create(ctx, path, t, NULL, &st));
    expect_error(ctx, elsa_store_append(ctx, st, "\xff\xfe", m->X, NULL), ELSA_EINPUT,
                 "not UTF-8", NULL);
    expect_ok(ctx, elsa_store_append(ctx, st, "ok", m->X, NULL));
    expect_error(ctx, elsa_store_label_set(ctx, st, "k", 0, "\xc3"), ELSA_EUSAGE, "UTF-8", NULL);
    elsa_store_close(&st);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

/* A store whose row datasets claim more rows than were written is refused
 * at open, naming the dataset. */
static void test_claimed_rows(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    const hsize_t claims[2] = {NSHAPES + 1, 1000000000000ull};
    const char *sets[] = {"/shapes/lengths", "/shapes/names"};
    for (int c = 0; c < 2; c++)
        for (int k = 0; k < 2; k++) {
            make_store(path, 0);
            hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
            hid_t d = H5Dopen2(f, sets[k], H5P_DEFAULT);
            hid_t sp = H5Dget_space(d);
            hsize_t dims[3];
            int rank = H5Sget_simple_extent_dims(sp, dims, NULL);
            H5Sclose(sp);
            dims[0] = claims[c];
            assert_true(rank > 0 && H5Dset_extent(d, dims) >= 0);
            H5Dclose(d);
            H5Fclose(f);
            elsa_context *ctx = elsa_context_alloc();
            elsa_store *s = NULL;
            int rc = elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s);
            /* a different N in one dataset is a shape mismatch; all of them
             * claiming more is caught by the written chunks (CLI tests) */
            expect_error(ctx, rc, ELSA_EINPUT, sets[k], NULL);
            assert_null(s);
            elsa_context_free(&ctx);
            unlink(path);
        }
    tu_rmdir_all(dir);
}

/* Temporary files of dead writers are counted, removed by the next update
 * (which says how many), and a live writer's is left alone. */
static void test_stale_temporaries(void **state)
{
    (void)state;
    char dir[512], path[600], stale[700], live[700];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    make_store(path, 0);
    pid_t dead = fork();
    if (dead == 0)
        _exit(0);
    waitpid(dead, NULL, 0);
    snprintf(stale, sizeof stale, "%s/.space.h5.elsa-tmp.%ld.1a2b", dir, (long)dead);
    snprintf(live, sizeof live, "%s/.space.h5.elsa-tmp.%ld.3c4d", dir, (long)getppid());
    FILE *f = fopen(stale, "w");
    fputs("1234567", f);
    fclose(f);
    f = fopen(live, "w");
    fputs("live", f);
    fclose(f);
    int64_t bytes = 0;
    char first[256];
    assert_int_equal(elsa_store_stale_temporaries(path, &bytes, first, sizeof first), 1);
    assert_int_equal(bytes, 7);
    assert_non_null(strstr(first, ".1a2b"));
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    assert_int_equal(elsa_store_stale_removed(s), 0); /* reading removes nothing */
    elsa_store_close(&s);
    assert_int_equal(access(stale, F_OK), 0);
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_UPDATE, NULL, &s));
    assert_int_equal(elsa_store_stale_removed(s), 1);
    /* the session's own temporary (this pid, locked) is not a dead one */
    assert_int_equal(elsa_store_stale_temporaries(path, NULL, NULL, 0), 0);
    elsa_store_close(&s);
    assert_int_equal(access(stale, F_OK), -1);
    assert_int_equal(access(live, F_OK), 0);
    unlink(live);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

/* Failing the n-th allocation anywhere in create/append/commit/open must
 * give ELSA_ENOMEM (or succeed), never crash or leak (ASan). */
static void test_fault_injection(void **state)
{
    (void)state;
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    elsa_mesh *m = shape(1, 0);
    elsa_topology *t = topo_of(m);
    int failures = 0;
    for (long n = 1; n < 400; n++) {
        elsa_context *ctx = elsa_context_alloc();
        elsa_store *s = NULL;
        unlink(path);
        elsa_context_fail_allocation(ctx, n, 0);
        int rc = elsa_store_create(ctx, path, t, NULL, &s);
        if (!rc)
            rc = elsa_store_append(ctx, s, "a", m->X, NULL);
        if (!rc)
            rc = elsa_store_label_set(ctx, s, "k", 0, "v");
        if (!rc)
            rc = elsa_store_commit(ctx, &s);
        elsa_store_close(&s);
        elsa_store *r = NULL;
        if (!rc)
            rc = elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &r);
        int64_t row;
        if (!rc)
            rc = elsa_store_row_index(ctx, r, "a", &row);
        elsa_store_close(&r);
        long made = elsa_context_fail_allocation(ctx, 0, 0);
        elsa_context_free(&ctx);
        if (rc) {
            assert_int_equal(rc, ELSA_ENOMEM);
            failures++;
        } else if (made < n)
            break; /* the whole sequence ran without reaching allocation n */
    }
    print_message("  %d injected allocation failures handled\n", failures);
    assert_true(failures > 5);
    assert_int_equal(count_temporaries(dir), 0);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    tu_rmdir_all(dir);
}

/* Real sets: import through elsa_mesh_read + elsa_store_append_mesh. */
static void import_set(const char *sub, int triangulate, int64_t N, int32_t V, int32_t E)
{
    char data[1024], dir[512], path[600];
    TU_REQUIRE_DATA(sub, data);
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/real.h5", dir);
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "ls '%s' | grep -Ei '\\.(obj|off|ply)$' | sort", data);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    char line[512];
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = triangulate;
    elsa_store *s = NULL;
    int64_t n = 0;
    while (fgets(line, sizeof line, p)) {
        line[strcspn(line, "\n")] = '\0';
        char file[1600];
        snprintf(file, sizeof file, "%s/%s", data, line);
        elsa_mesh *m = NULL;
        expect_ok(ctx, elsa_mesh_read(ctx, file, &ro, &m, NULL));
        if (!s) {
            elsa_topology *t = topo_of(m);
            expect_ok(ctx, elsa_store_create(ctx, path, t, NULL, &s));
            elsa_topology_free(&t);
        }
        *strrchr(line, '.') = '\0';
        expect_ok(ctx, elsa_store_append_mesh(ctx, s, line, m, file, 0, NULL));
        elsa_mesh_free(&m);
        n++;
    }
    pclose(p);
    expect_ok(ctx, elsa_store_commit(ctx, &s));
    expect_ok(ctx, elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s));
    print_message("  %s: N %lld V %d E %d F %d\n", sub, (long long)elsa_store_N(s),
                  elsa_store_V(s), elsa_store_E(s), elsa_store_F(s));
    assert_int_equal(elsa_store_N(s), N);
    assert_int_equal(elsa_store_V(s), V);
    assert_int_equal(elsa_store_E(s), E);
    assert_int_equal(n, N);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

static void test_real_ict(void **state) { (void)state; import_set("ict-face", 1, 45, 11248, 33538); }
static void test_real_horse(void **state) { (void)state; import_set("horse-poses", 0, 11, 8431, 25274); }
static void test_real_hand(void **state) { (void)state; import_set("hand-gestures", 0, 31, 1515, 4539); }
static void test_real_cactus(void **state) { (void)state; import_set("cactus", 0, 19, 5261, 15777); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),    cmocka_unit_test(test_stripes),
        cmocka_unit_test(test_fletcher), cmocka_unit_test(test_stripes_verified),
        cmocka_unit_test(test_labels),
        cmocka_unit_test(test_label_csv),     cmocka_unit_test(test_results),
        cmocka_unit_test(test_refusals),      cmocka_unit_test(test_connectivity),
        cmocka_unit_test(test_append),        cmocka_unit_test(test_fault_injection),
        cmocka_unit_test(test_text_valid),    cmocka_unit_test(test_claimed_rows),
        cmocka_unit_test(test_stale_temporaries),
        cmocka_unit_test(test_real_ict),      cmocka_unit_test(test_real_horse),
        cmocka_unit_test(test_real_hand),     cmocka_unit_test(test_real_cactus),
    };
    if (getenv("ELSA_TEST_FILTER")) /* e.g. ELSA_TEST_FILTER=test_append */
        cmocka_set_test_filter(getenv("ELSA_TEST_FILTER"));
    return cmocka_run_group_tests(tests, NULL, NULL);
}
