/* The stated truths of every synthetic kind. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "synth.h"

#include <hdf5.h>

static elsa_context *ctx_new(void)
{
    elsa_context *ctx = elsa_context_alloc();
    assert_non_null(ctx);
    return ctx;
}

#define CHECK_OK(ctx, call)                                                 \
    do {                                                                    \
        int rc_ = (call);                                                   \
        if (rc_)                                                            \
            print_message("unexpected: %s\n", elsa_context_message(ctx));   \
        assert_int_equal(rc_, ELSA_OK);                                     \
    } while (0)

static double *positions(elsa_context *ctx, const elsa_synth_set *s, int32_t i)
{
    double *X = malloc(sizeof(double) * 3 * (size_t)s->V);
    assert_non_null(X);
    CHECK_OK(ctx, elsa_synth_set_positions(ctx, s, i, X));
    return X;
}

/* Every mesh: one shared connectivity that passes elsa_topology_alloc with the
 * expected genus and boundary, finite positions, no degenerate triangle,
 * outward orientation when closed.  Returns the smallest corner angle in
 * degrees over the meshes other than mesh `skip` (-1: none). */
static double check_set(elsa_context *ctx, const elsa_synth_set *s, int skip)
{
    elsa_topology *t = NULL;
    CHECK_OK(ctx, elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t));
    assert_int_equal(t->n_components, 1);
    if (s->genus >= 0)
        assert_int_equal(t->genus, s->genus);
    if (s->boundary_loops >= 0)
        assert_int_equal(t->n_boundary_loops, s->boundary_loops);
    double *L = malloc(sizeof(double) * (size_t)t->E), *th = malloc(sizeof(double) * 3 * (size_t)t->F);
    assert_non_null(L);
    assert_non_null(th);
    double amin = M_PI;
    for (int32_t i = 0; i < s->n; i++) {
        double *X = positions(ctx, s, i);
        for (int32_t v = 0; v < 3 * s->V; v++)
            assert_true(isfinite(X[v]));
        elsa_mesh_edge_lengths(t, X, L);
        CHECK_OK(ctx, elsa_mesh_lengths_check(ctx, t, L, NULL));
        elsa_mesh_corner_angles(t, L, th);
        for (int32_t c = 0; c < 3 * t->F && i != skip; c++)
            amin = fmin(amin, th[c]);
        if (t->n_boundary_loops == 0)
            assert_true(elsa_mesh_volume(t, X) > 0);
        assert_non_null(s->names[i]);
        for (int32_t k = 0; k < s->n_keys; k++)
            assert_non_null(s->values[(size_t)i * s->n_keys + k]);
        free(X);
    }
    free(L);
    free(th);
    elsa_topology_free(&t);
    return amin * 180 / M_PI;
}

typedef int (*shape_fn)(elsa_context *, const elsa_synth_shape_options *, elsa_synth_set **);

static void test_shapes_valid(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    const struct { const char *name; shape_fn fn; int open; double min_angle; } kinds[] = {
        {"barbell", elsa_synth_barbell, 0, 8}, {"arm", elsa_synth_arm, 0, 10},
        {"bend", elsa_synth_bend, 0, 12},       {"bend", elsa_synth_bend, 1, 12},
        {"torus-barrel", elsa_synth_torus_barrel, 0, 3},
    };
    for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++) {
        elsa_synth_shape_options o = elsa_synth_shape_options_default();
        o.open = kinds[k].open;
        o.steps = 3;
        elsa_synth_set *s = NULL;
        CHECK_OK(ctx, kinds[k].fn(ctx, &o, &s));
        assert_string_equal(s->kind, kinds[k].name);
        /* the arm's LBS pose (mesh 1) collapses at the joint on purpose */
        double a = check_set(ctx, s, strcmp(s->kind, "arm") ? -1 : 1);
        print_message("%s%s: %d meshes V %d F %d, smallest corner angle %.1f deg\n", s->kind,
                      o.open ? " --open" : "", s->n, s->V, s->F, a);
        assert_true(a > kinds[k].min_angle);
        assert_true(s->V > 1500 && s->V < 3500); /* near the default 2500 */
        elsa_synth_set_free(&s);
        assert_null(s);
    }
    elsa_synth_set *s = NULL;
    CHECK_OK(ctx, elsa_synth_icosahedron(ctx, &s));
    assert_true(check_set(ctx, s, -1) > 59.9);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

static void test_determinism(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    /* faces: the same seed gives the same bytes, another seed other shapes */
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 2;
    fo.vertices = 800;
    elsa_synth_set *a = NULL, *b = NULL, *c = NULL;
    CHECK_OK(ctx, elsa_synth_faces(ctx, &fo, &a));
    CHECK_OK(ctx, elsa_synth_faces(ctx, &fo, &b));
    fo.seed = 2;
    CHECK_OK(ctx, elsa_synth_faces(ctx, &fo, &c));
    assert_int_equal(a->n, 6);
    assert_memory_equal(a->faces, c->faces, sizeof(int32_t) * 3 * (size_t)a->F);
    for (int32_t i = 0; i < a->n; i++) {
        double *x = positions(ctx, a, i), *y = positions(ctx, b, i), *z = positions(ctx, c, i);
        assert_memory_equal(x, y, sizeof(double) * 3 * (size_t)a->V);
        assert_memory_not_equal(x, z, sizeof(double) * 3 * (size_t)a->V);
        assert_string_equal(a->names[i], b->names[i]);
        for (int32_t k = 0; k < a->n_keys; k++)
            assert_string_equal(a->values[(size_t)i * a->n_keys + k],
                                b->values[(size_t)i * a->n_keys + k]);
        free(x), free(y), free(z);
    }
    elsa_synth_set_free(&a), elsa_synth_set_free(&b), elsa_synth_set_free(&c);
    /* torus-barrel: the diagonals come from the seed */
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    CHECK_OK(ctx, elsa_synth_torus_barrel(ctx, &so, &a));
    CHECK_OK(ctx, elsa_synth_torus_barrel(ctx, &so, &b));
    so.seed = 99;
    CHECK_OK(ctx, elsa_synth_torus_barrel(ctx, &so, &c));
    assert_memory_equal(a->faces, b->faces, sizeof(int32_t) * 3 * (size_t)a->F);
    assert_memory_not_equal(a->faces, c->faces, sizeof(int32_t) * 3 * (size_t)a->F);
    elsa_synth_set_free(&a), elsa_synth_set_free(&b), elsa_synth_set_free(&c);
    elsa_context_free(&ctx);
}

static void test_written_files_deterministic(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    char d1[512], d2[512], p1[1024], p2[1024];
    tu_tmpdir(d1, sizeof d1);
    tu_tmpdir(d2, sizeof d2);
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    elsa_synth_set *a = NULL, *b = NULL;
    CHECK_OK(ctx, elsa_synth_barbell(ctx, &so, &a));
    CHECK_OK(ctx, elsa_synth_barbell(ctx, &so, &b));
    for (int fmt = 0; fmt < 3; fmt++) {
        CHECK_OK(ctx, elsa_synth_write_mesh(ctx, a, 3, d1, fmt));
        CHECK_OK(ctx, elsa_synth_write_mesh(ctx, b, 3, d2, fmt));
        snprintf(p1, sizeof p1, "%s/box_long.%s", d1, elsa_synth_format_name(fmt));
        snprintf(p2, sizeof p2, "%s/box_long.%s", d2, elsa_synth_format_name(fmt));
        FILE *f1 = fopen(p1, "rb"), *f2 = fopen(p2, "rb");
        assert_non_null(f1);
        assert_non_null(f2);
        int c1, c2;
        long n = 0;
        do {
            c1 = fgetc(f1), c2 = fgetc(f2);
            assert_int_equal(c1, c2);
            n++;
        } while (c1 != EOF);
        assert_true(n > 1000);
        fclose(f1), fclose(f2);
        /* and the file holds the exact positions (ply binary, 17 digits else) */
        elsa_mesh *m = NULL;
        CHECK_OK(ctx, elsa_mesh_read(ctx, p1, NULL, &m, NULL));
        double *X = positions(ctx, a, 3);
        assert_int_equal(m->V, a->V);
        assert_memory_equal(m->faces, a->faces, sizeof(int32_t) * 3 * (size_t)a->F);
        assert_memory_equal(m->X, X, sizeof(double) * 3 * (size_t)a->V);
        free(X);
        elsa_mesh_free(&m);
    }
    assert_int_equal(elsa_synth_write_mesh(ctx, a, 0, d1, 7), ELSA_EUSAGE);
    assert_int_equal(elsa_synth_write_mesh(ctx, a, 4, d1, 0), ELSA_EUSAGE);
    assert_int_equal(elsa_synth_write_mesh(ctx, a, 0, "/nonexistent/dir", 0), ELSA_EIO);
    assert_int_equal(elsa_synth_write_labels(ctx, a, "/nonexistent/dir"), ELSA_EIO);
    elsa_synth_set_free(&a), elsa_synth_set_free(&b);
    tu_rmdir_all(d1);
    tu_rmdir_all(d2);
    elsa_context_free(&ctx);
}

static void test_icosahedron(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    elsa_synth_set *s = NULL;
    CHECK_OK(ctx, elsa_synth_icosahedron(ctx, &s));
    assert_int_equal(s->n, 2);
    assert_int_equal(s->V, 12);
    elsa_topology *t = NULL;
    CHECK_OK(ctx, elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t));
    double *A = positions(ctx, s, 0), *B = positions(ctx, s, 1), LA[30], LB[30];
    elsa_mesh_edge_lengths(t, A, LA);
    elsa_mesh_edge_lengths(t, B, LB);
    assert_int_equal(t->E, 30);
    const double edge = 4.0 / sqrt(10.0 + 2.0 * sqrt(5.0)); /* regular, circumradius 1 */
    for (int e = 0; e < 30; e++) {
        assert_double_equal(LA[e], LB[e], 1e-15);
        assert_double_equal(LA[e], edge, 1e-14);
    }
    /* two embeddings: vertex 0 moved through the plane, the rest fixed */
    assert_true(fabs(A[2] - B[2]) > 1.0);
    assert_memory_equal(A + 3, B + 3, sizeof(double) * 33);
    double va = elsa_mesh_volume(t, A), vb = elsa_mesh_volume(t, B);
    assert_double_equal(va, 5.0 / 12.0 * (3 + sqrt(5.0)) * edge * edge * edge, 1e-12);
    assert_true(vb > 0 && vb < va - 0.1);
    /* bending angles: five edges change sign */
    double bA[30], bB[30];
    elsa_mesh_bending_angles(t, A, bA);
    elsa_mesh_bending_angles(t, B, bB);
    int flipped = 0;
    for (int e = 0; e < 30; e++)
        flipped += bA[e] > 0 && bB[e] < 0;
    assert_int_equal(flipped, 5);
    assert_string_equal(elsa_synth_set_label(s, 1, "shape"), "pushed");
    assert_double_equal(strtod(elsa_synth_set_label(s, 1, "volume"), NULL), vb, 1e-15);
    free(A), free(B);
    elsa_topology_free(&t);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

static void test_barbell(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    elsa_synth_set *s = NULL;
    elsa_synth_shape_options o = elsa_synth_shape_options_default();
    CHECK_OK(ctx, elsa_synth_barbell(ctx, &o, &s));
    assert_int_equal(s->n, 4);
    double *X[4];
    for (int i = 0; i < 4; i++)
        X[i] = positions(ctx, s, i);
    assert_string_equal(s->names[0], "round_short");
    assert_string_equal(s->names[3], "box_long");
    assert_string_equal(elsa_synth_set_label(s, 2, "ends"), "box");
    assert_string_equal(elsa_synth_set_label(s, 2, "bar"), "short");
    /* bar vertices: on the bar cylinder r = 0.35 within |z| <= bar/2 */
    int32_t nbar = 0, nend = 0;
    for (int32_t v = 0; v < s->V; v++) {
        const double *p = X[0] + 3 * v;
        int bar = fabs(hypot(p[0], p[1]) - 0.35) < 1e-12 && fabs(p[2]) <= 0.75 + 1e-12;
        if (bar) { /* the same for both ends at one bar length */
            nbar++;
            assert_memory_equal(X[0] + 3 * v, X[2] + 3 * v, 3 * sizeof(double));
            assert_memory_equal(X[1] + 3 * v, X[3] + 3 * v, 3 * sizeof(double));
            assert_true(fabs(X[1][3 * v + 2]) <= 1.5 + 1e-12); /* still on the long bar */
        } else { /* an end vertex: round and box differ */
            nend++;
            double d0 = 0, d1 = 0;
            for (int c = 0; c < 3; c++) {
                d0 += fabs(X[0][3 * v + c] - X[2][3 * v + c]);
                d1 += fabs(X[1][3 * v + c] - X[3][3 * v + c]);
            }
            assert_true(d0 > 1e-6 && d1 > 1e-6);
            /* and round ends are spheres of radius 1 */
            double zc = (p[2] > 0 ? 1 : -1) * (0.75 + sqrt(1 - 0.35 * 0.35));
            assert_double_equal(hypot(hypot(p[0], p[1]), p[2] - zc), 1.0, 1e-12);
        }
    }
    assert_true(nbar > s->V / 3 && nend > s->V / 4);
    /* the bar vertices do move between the two bar lengths */
    int moved = 0;
    for (int32_t v = 0; v < s->V; v++)
        moved += X[0][3 * v + 2] != X[1][3 * v + 2];
    assert_true(moved > s->V * 9 / 10); /* (nearly) every vertex shifts along z */
    for (int i = 0; i < 4; i++)
        free(X[i]);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

static void test_arm(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    elsa_synth_set *s = NULL;
    elsa_synth_shape_options o = elsa_synth_shape_options_default();
    CHECK_OK(ctx, elsa_synth_arm(ctx, &o, &s));
    assert_int_equal(s->n, 3);
    assert_true(s->V >= 2400 && s->V <= 2600); /* the paper's arm: 2,502 */
    elsa_topology *t = NULL;
    CHECK_OK(ctx, elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t));
    double *S = positions(ctx, s, 0), *B1 = positions(ctx, s, 1), *B2 = positions(ctx, s, 2);
    double *L0 = malloc(sizeof(double) * t->E), *L1 = malloc(sizeof(double) * t->E),
           *L2 = malloc(sizeof(double) * t->E);
    elsa_mesh_edge_lengths(t, S, L0);
    elsa_mesh_edge_lengths(t, B1, L1);
    elsa_mesh_edge_lengths(t, B2, L2);
    double bound = elsa_synth_arm_bound(s), m1 = 0, m2 = 0, out2 = 0, ring2 = 0;
    assert_double_equal(bound, 0.5 * (M_PI / 2) / 5.0, 2e-3);
    for (int32_t e = 0; e < t->E; e++) {
        const double *a = S + 3 * t->edges[2 * e], *b = S + 3 * t->edges[2 * e + 1];
        double r1 = fabs(L1[e] / L0[e] - 1), r2 = fabs(L2[e] / L0[e] - 1);
        m1 = fmax(m1, r1), m2 = fmax(m2, r2);
        if ((a[0] < -2.5 && b[0] < -2.5) || (a[0] > 2.5 && b[0] > 2.5))
            out2 = fmax(out2, r2); /* outside the bend region: rigid */
        if (a[0] == b[0])
            ring2 = fmax(ring2, r2); /* cross-section edges: rigid */
    }
    print_message("arm: lbs max rel change %.4f, bend %.6f, bound %.6f\n", m1, m2, bound);
    assert_true(m2 <= bound);
    assert_true(m2 > 0.5 * bound); /* the bound is not vacuous */
    assert_true(m1 > bound);       /* LBS does not meet it: the joint collapses */
    assert_true(m1 > 0.5);
    assert_true(out2 < 1e-12);
    assert_true(ring2 < 1e-12);
    assert_double_equal(strtod(elsa_synth_set_label(s, 2, "max_rel_change"), NULL), m2, 1e-12);
    assert_double_equal(strtod(elsa_synth_set_label(s, 1, "max_rel_change"), NULL), m1, 1e-12);
    /* the forearm is turned by the angle in both bends */
    double dir1[2] = {B1[3 * (s->V - 1)], B1[3 * (s->V - 1) + 1]};
    assert_true(fabs(dir1[0]) < 1e-9 && dir1[1] > 5);
    free(S), free(B1), free(B2), free(L0), free(L1), free(L2);
    elsa_topology_free(&t);
    elsa_synth_set_free(&s);
    assert_double_equal(elsa_synth_arm_bound(NULL), -1, 0);
    elsa_context_free(&ctx);
}

static void test_bend_sizes(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    const int32_t want[][2] = {{2500, 2562}, {10000, 10242}, {16000, 16002}, {58000, 57762}};
    for (int i = 0; i < 4; i++) {
        elsa_synth_shape_options o = elsa_synth_shape_options_default();
        o.vertices = want[i][0];
        elsa_synth_set *s = NULL;
        CHECK_OK(ctx, elsa_synth_bend(ctx, &o, &s));
        assert_int_equal(s->V, want[i][1]);
        assert_int_equal(s->F, 2 * s->V - 4);
        if (i < 2)
            check_set(ctx, s, -1);
        elsa_synth_set_free(&s);
        o.open = 1;
        CHECK_OK(ctx, elsa_synth_bend(ctx, &o, &s));
        assert_true(s->V < want[i][1] && s->V > want[i][1] * 8 / 10);
        elsa_topology *t = NULL;
        CHECK_OK(ctx, elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t));
        assert_int_equal(t->n_boundary_loops, 1);
        assert_int_equal(t->genus, 0);
        elsa_topology_free(&t);
        elsa_synth_set_free(&s);
    }
    /* the bent pose bends: the far end turns by the angle */
    elsa_synth_shape_options o = elsa_synth_shape_options_default();
    o.steps = 5;
    elsa_synth_set *s = NULL;
    CHECK_OK(ctx, elsa_synth_bend(ctx, &o, &s));
    assert_int_equal(s->n, 5);
    assert_string_equal(s->names[4], "bend004");
    assert_double_equal(strtod(elsa_synth_set_label(s, 2, "angle"), NULL), 45, 1e-12);
    double *X0 = positions(ctx, s, 0), *X4 = positions(ctx, s, 4);
    double ymax0 = -1e9, ymax4 = -1e9;
    for (int32_t v = 0; v < s->V; v++)
        ymax0 = fmax(ymax0, X0[3 * v + 1]), ymax4 = fmax(ymax4, X4[3 * v + 1]);
    assert_double_equal(ymax0, 1.0, 1e-3);
    assert_true(ymax4 > 2.0);
    free(X0), free(X4);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

static void test_torus_barrel(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    elsa_synth_shape_options o = elsa_synth_shape_options_default();
    o.stretch = 3.5;
    elsa_synth_set *s = NULL;
    CHECK_OK(ctx, elsa_synth_torus_barrel(ctx, &o, &s));
    double *A = positions(ctx, s, 0), *B = positions(ctx, s, 1), zmax = 0;
    for (int32_t v = 0; v < s->V; v++) {
        assert_true(A[3 * v] == B[3 * v] && A[3 * v + 1] == B[3 * v + 1]);
        assert_double_equal(B[3 * v + 2], 3.5 * A[3 * v + 2], 1e-15);
        zmax = fmax(zmax, B[3 * v + 2]);
    }
    assert_double_equal(zmax, 3.5 * 0.4, 1e-2);
    /* both diagonals occur */
    int type0 = 0;
    for (int32_t f = 0; f < s->F; f += 2)
        type0 += s->faces[3 * f + 3] == s->faces[3 * f];
    assert_true(type0 > s->F / 8 && type0 < 3 * s->F / 8);
    free(A), free(B);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

/* Splits a CSV line (no quoting in synth labels) into at most n fields. */
static int split_csv(char *line, char **f, int n)
{
    int k = 0;
    line[strcspn(line, "\r\n")] = '\0';
    for (char *p = line; k < n;) {
        f[k++] = p;
        char *c = strchr(p, ',');
        if (!c)
            break;
        *c = '\0';
        p = c + 1;
    }
    return k;
}

static void test_faces_labels(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    elsa_synth_faces_options o = elsa_synth_faces_options_default();
    o.subjects = 3;
    o.vertices = 3000;
    o.expressions = (1u << ELSA_SYNTH_HAPPY) | (1u << ELSA_SYNTH_ANGRY) | 1u;
    elsa_synth_set *s = NULL;
    CHECK_OK(ctx, elsa_synth_faces(ctx, &o, &s));
    double a = check_set(ctx, s, -1);
    print_message("faces: V %d F %d, smallest corner angle %.1f deg\n", s->V, s->F, a);
    assert_true(a > 20);
    assert_int_equal(s->n, 9);
    char dir[512], path[4700], line[4096];
    tu_tmpdir(dir, sizeof dir);
    for (int32_t i = 0; i < s->n; i++)
        CHECK_OK(ctx, elsa_synth_write_mesh(ctx, s, i, dir, ELSA_SYNTH_PLY));
    CHECK_OK(ctx, elsa_synth_write_labels(ctx, s, dir));
    snprintf(path, sizeof path, "%s/labels.csv", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char *col[16];
    assert_non_null(fgets(line, sizeof line, f));
    assert_int_equal(split_csv(line, col, 16), 9);
    const char *hdr[9] = {"name", "subject", "expression", "intensity", "width",
                          "nose", "chin",    "cheeks",     "brow"};
    for (int k = 0; k < 9; k++)
        assert_string_equal(col[k], hdr[k]);
    double *X = malloc(sizeof(double) * 3 * (size_t)s->V);
    int rows = 0;
    double happy_t[3] = {0};
    while (fgets(line, sizeof line, f)) {
        assert_int_equal(split_csv(line, col, 16), 9);
        /* the row names a file that holds exactly the face of the row's truth */
        snprintf(path, sizeof path, "%s/%s.ply", dir, col[0]);
        elsa_mesh *m = NULL;
        CHECK_OK(ctx, elsa_mesh_read(ctx, path, NULL, &m, NULL));
        int e = elsa_synth_expression_parse(col[2]);
        assert_true(e >= 0);
        char expect[64];
        snprintf(expect, sizeof expect, "%s_%s", col[1], col[2]);
        assert_string_equal(col[0], expect);
        elsa_synth_face_params p = {strtod(col[4], NULL), strtod(col[5], NULL),
                                    strtod(col[6], NULL), strtod(col[7], NULL),
                                    strtod(col[8], NULL)};
        double t = strtod(col[3], NULL);
        if (e == ELSA_SYNTH_NEUTRAL)
            assert_true(t == 0);
        else
            assert_true(t >= 0.5 && t <= 1.0);
        if (e == ELSA_SYNTH_HAPPY)
            happy_t[rows / 3] = t;
        CHECK_OK(ctx, elsa_synth_face_shape(ctx, s, &p, e, t, X));
        assert_memory_equal(m->X, X, sizeof(double) * 3 * (size_t)s->V);
        assert_memory_equal(m->faces, s->faces, sizeof(int32_t) * 3 * (size_t)s->F);
        /* a wrong truth would not reproduce the file */
        p.nose += 0.1;
        CHECK_OK(ctx, elsa_synth_face_shape(ctx, s, &p, e, t, X));
        assert_memory_not_equal(m->X, X, sizeof(double) * 3 * (size_t)s->V);
        elsa_mesh_free(&m);
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 9);
    assert_true(happy_t[0] != happy_t[1]); /* per-subject intensity */
    /* expressions move the intended regions: happy raises the mouth corners */
    elsa_synth_face_params z = {0};
    double *N = malloc(sizeof(double) * 3 * (size_t)s->V);
    CHECK_OK(ctx, elsa_synth_face_shape(ctx, s, &z, ELSA_SYNTH_NEUTRAL, 0, N));
    CHECK_OK(ctx, elsa_synth_face_shape(ctx, s, &z, ELSA_SYNTH_HAPPY, 1, X));
    double up = 0, top = 0;
    for (int32_t v = 0; v < s->V; v++) {
        double dy = X[3 * v + 1] - N[3 * v + 1];
        up = fmax(up, dy);
        if (N[3 * v + 1] > 0.6)
            top = fmax(top, fabs(dy));
    }
    assert_true(up > 0.04);
    assert_true(top < 1e-6); /* the forehead stays */
    CHECK_OK(ctx, elsa_synth_face_shape(ctx, s, &z, ELSA_SYNTH_ANGRY, 1, X));
    double down = 0;
    for (int32_t v = 0; v < s->V; v++)
        down = fmin(down, X[3 * v + 1] - N[3 * v + 1]);
    assert_true(down < -0.04);
    assert_int_equal(elsa_synth_face_shape(ctx, s, &z, 7, 1, X), ELSA_EUSAGE);
    free(N);
    free(X);
    tu_rmdir_all(dir);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

static void test_faces_big(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    elsa_synth_faces_options o = elsa_synth_faces_options_default();
    o.subjects = 1;
    o.vertices = 58327;
    o.expressions = 1u << ELSA_SYNTH_HAPPY;
    elsa_synth_set *s = NULL;
    CHECK_OK(ctx, elsa_synth_faces(ctx, &o, &s));
    assert_int_equal(s->V, 58381); /* k = 139 */
    double a = check_set(ctx, s, -1);
    print_message("faces 58k: smallest corner angle %.1f deg\n", a);
    assert_true(a > 20);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

static void test_bad_options(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    elsa_synth_set *s = NULL;
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 0;
    assert_int_equal(elsa_synth_faces(ctx, &fo, &s), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "subjects"));
    fo = elsa_synth_faces_options_default();
    fo.expressions = 0;
    assert_int_equal(elsa_synth_faces(ctx, &fo, &s), ELSA_EUSAGE);
    fo = elsa_synth_faces_options_default();
    fo.vertices = 5;
    assert_int_equal(elsa_synth_faces(ctx, &fo, &s), ELSA_EUSAGE);
    fo = elsa_synth_faces_options_default();
    fo.intensity_min = 2, fo.intensity_max = 1;
    assert_int_equal(elsa_synth_faces(ctx, &fo, &s), ELSA_EUSAGE);
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.angle = 181;
    assert_int_equal(elsa_synth_arm(ctx, &so, &s), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "angle"));
    so = elsa_synth_shape_options_default();
    so.steps = 1;
    assert_int_equal(elsa_synth_bend(ctx, &so, &s), ELSA_EUSAGE);
    so = elsa_synth_shape_options_default();
    so.stretch = 0;
    assert_int_equal(elsa_synth_torus_barrel(ctx, &so, &s), ELSA_EUSAGE);
    so = elsa_synth_shape_options_default();
    so.vertices = 3;
    assert_int_equal(elsa_synth_barbell(ctx, &so, &s), ELSA_EUSAGE);
    elsa_synth_ict_options io = elsa_synth_ict_options_default();
    io.model = "/nonexistent/ict-face";
    assert_int_equal(elsa_synth_ict(ctx, &io, &s), ELSA_EIO);
    assert_non_null(strstr(elsa_context_message(ctx), "/nonexistent/ict-face"));
    assert_null(s);
    CHECK_OK(ctx, elsa_synth_icosahedron(ctx, &s));
    double X[36];
    assert_int_equal(elsa_synth_set_positions(ctx, s, 2, X), ELSA_EUSAGE);
    assert_int_equal(elsa_synth_set_positions(ctx, s, -1, X), ELSA_EUSAGE);
    assert_null(elsa_synth_set_label(s, 0, "nosuchkey"));
    assert_int_equal(elsa_synth_face_shape(ctx, s, NULL, 0, 0, X), ELSA_EUSAGE);
    assert_int_equal(elsa_synth_ict_compose(ctx, s, NULL, 0, 0, X), ELSA_EUSAGE);
    elsa_synth_set_free(&s);
    elsa_synth_set_free(&s); /* NULL-safe */
    elsa_synth_set_free(NULL);
    elsa_context_free(&ctx);
}

/* Every allocation failure is reported as ELSA_ENOMEM and leaks nothing
 * (run under ASan to see the second part). */
static void test_fault_injection(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    for (int kind = 0; kind < 6; kind++) {
        long n_alloc = 0;
        for (long n = 1;; n++) {
            elsa_context_fail_allocation(ctx, n, 1);
            elsa_synth_set *s = NULL;
            elsa_synth_faces_options fo = elsa_synth_faces_options_default();
            fo.subjects = 2, fo.vertices = 100;
            elsa_synth_shape_options so = elsa_synth_shape_options_default();
            so.vertices = 200, so.open = 1;
            int rc = kind == 0   ? elsa_synth_faces(ctx, &fo, &s)
                     : kind == 1 ? elsa_synth_barbell(ctx, &so, &s)
                     : kind == 2 ? elsa_synth_arm(ctx, &so, &s)
                     : kind == 3 ? elsa_synth_bend(ctx, &so, &s)
                     : kind == 4 ? elsa_synth_torus_barrel(ctx, &so, &s)
                                 : elsa_synth_icosahedron(ctx, &s);
            n_alloc = elsa_context_fail_allocation(ctx, 0, 0);
            if (rc == ELSA_OK) {
                elsa_synth_set_free(&s);
                break;
            }
            assert_int_equal(rc, ELSA_ENOMEM);
            assert_null(s);
        }
        assert_true(n_alloc > 3);
    }
    elsa_context_free(&ctx);
}

/* A 3 x 3 grid of quads written as an ICT-FaceKit OBJ: vertex (i, j) at
 * (i + di, j, dz (i j)) with 6 decimals (or 7 when odd). */
static void tiny_obj(const char *dir, const char *name, double di, double dz, int odd)
{
    char path[1200], text[4096];
    size_t n = 0;
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++)
            n += (size_t)snprintf(text + n, sizeof text - n, odd ? "v %.7f %.6f %.6f\n"
                                  : "v %.6f %.6f %.6f\n", i + di + (odd ? 1e-7 : 0), (double)j,
                                  dz * i * j);
    static const int q[4][4] = {{1, 2, 5, 4}, {2, 3, 6, 5}, {4, 5, 8, 7}, {5, 6, 9, 8}};
    for (int f = 0; f < 4; f++)
        n += (size_t)snprintf(text + n, sizeof text - n, "f %d %d %d %d\n", q[f][0], q[f][1],
                              q[f][2], q[f][3]);
    snprintf(path, sizeof path, "%s/%s.obj", dir, name);
    tu_write_file(path, text);
}

/* A packed model gives the same subjects as its folder; damaged packs and
 * coordinates the pack cannot keep exactly are refused by name; the model
 * shipped with elsa reads. */
static void test_ict_pack(void **state)
{
    (void)state;
    elsa_context *ctx = ctx_new();
    char dir[512], folder[600], pack[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(folder, sizeof folder, "%s/model", dir);
    snprintf(pack, sizeof pack, "%s/model.h5", dir);
    mkdir(folder, 0755);
    tiny_obj(folder, "neutral", 0, 0.25, 0);
    tiny_obj(folder, "identity000", 0.125, 0.5, 0);
    tiny_obj(folder, "identity001", -0.375, 0.75, 0);
    tiny_obj(folder, "jawOpen", 0.015625, 1.25, 0);
    CHECK_OK(ctx, elsa_synth_ict_pack(ctx, folder, pack));
    elsa_synth_ict_options o = elsa_synth_ict_options_default();
    o.subjects = 3;
    o.expressions = 1u; /* neutral: needs no expression shapes */
    elsa_synth_set *a = NULL, *b = NULL;
    o.model = folder;
    CHECK_OK(ctx, elsa_synth_ict(ctx, &o, &a));
    o.model = pack;
    CHECK_OK(ctx, elsa_synth_ict(ctx, &o, &b));
    assert_int_equal(elsa_synth_ict_identities(b), 2);
    assert_int_equal(a->F, 8);
    assert_memory_equal(a->faces, b->faces, sizeof(int32_t) * 3 * 8);
    for (int32_t i = 0; i < a->n; i++) {
        double *X = positions(ctx, a, i), *Y = positions(ctx, b, i);
        assert_memory_equal(X, Y, sizeof(double) * 3 * 9);
        free(X);
        free(Y);
    }
    elsa_synth_set_free(&a);
    elsa_synth_set_free(&b);
    o.identities = 3;
    assert_int_equal(elsa_synth_ict(ctx, &o, &b), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "only 2 identity modes, 3 asked for"));
    o.identities = 0;
    /* happy needs mouthSmile_L, which the pack lacks */
    o.expressions = 3u;
    assert_int_equal(elsa_synth_ict(ctx, &o, &b), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "no dataset /expressions/mouthSmile_L"));
    o.expressions = 1u;
    /* damaged: the identity modes removed */
    hid_t f = H5Fopen(pack, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_true(H5Ldelete(f, "/identity", H5P_DEFAULT) >= 0);
    H5Fclose(f);
    assert_int_equal(elsa_synth_ict(ctx, &o, &b), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "model.h5: no dataset /identity"));
    /* damaged: the faces of the wrong shape */
    CHECK_OK(ctx, elsa_synth_ict_pack(ctx, folder, pack));
    f = H5Fopen(pack, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(H5Ldelete(f, "/faces", H5P_DEFAULT) >= 0);
    hsize_t five = 5;
    hid_t sp = H5Screate_simple(1, &five, NULL);
    hid_t d = H5Dcreate2(f, "/faces", H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(d >= 0);
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(f);
    assert_int_equal(elsa_synth_ict(ctx, &o, &b), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "dataset /faces: not an integer array of F x 3"));
        /* not a model: an HDF5 file without the format attribute, and not HDF5 */
    f = H5Fcreate(pack, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
    assert_int_equal(elsa_synth_ict(ctx, &o, &b), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "attribute format is not"));
    tu_write_file(pack, "not hdf5\n");
    assert_int_equal(elsa_synth_ict(ctx, &o, &b), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "not an HDF5 file"));
    /* a seventh decimal cannot be packed exactly */
    tiny_obj(folder, "identity001", -0.375, 0.75, 1);
    assert_int_equal(elsa_synth_ict_pack(ctx, folder, pack), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "identity001.obj: vertex 0: coordinate"));
    assert_int_equal(elsa_synth_ict_pack(ctx, "/nonexistent/model", pack), ELSA_EIO);
    /* the model shipped with elsa */
    o = elsa_synth_ict_options_default();
    o.subjects = 1;
    o.identities = 2;
    CHECK_OK(ctx, elsa_synth_ict(ctx, &o, &b));
    assert_int_equal(b->V, 11248);
    assert_int_equal(b->n, 3);
    elsa_synth_set_free(&b);
    tu_rmdir_all(dir);
    elsa_context_free(&ctx);
}

static void test_ict(void **state)
{
    (void)state;
    char dir[1024];
    TU_REQUIRE_DATA("ict-face", dir);
    elsa_context *ctx = ctx_new();
    elsa_synth_ict_options o = elsa_synth_ict_options_default();
    o.model = dir;
    o.subjects = 2;
    elsa_synth_set *s = NULL;
    CHECK_OK(ctx, elsa_synth_ict(ctx, &o, &s));
    assert_int_equal(s->n, 6);
    assert_int_equal(s->V, 11248);
    int32_t nid = elsa_synth_ict_identities(s);
    assert_int_equal(nid, 30);
    assert_int_equal(s->n_keys, 3 + nid);
    elsa_topology *t = NULL;
    CHECK_OK(ctx, elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t));
    assert_int_equal(t->euler, -2);
    elsa_topology_free(&t);
    size_t n3 = 3 * (size_t)s->V;
    double *X = malloc(n3 * sizeof *X), *Y = malloc(n3 * sizeof *Y), *Z = malloc(n3 * sizeof *Z);
    double *w1 = calloc((size_t)nid, sizeof *w1), *w2 = calloc((size_t)nid, sizeof *w2),
           *w12 = calloc((size_t)nid, sizeof *w12);
    /* w = 0 gives neutral.obj exactly */
    char path[1200];
    snprintf(path, sizeof path, "%s/neutral.obj", dir);
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = 1;
    elsa_mesh *neutral = NULL;
    CHECK_OK(ctx, elsa_mesh_read(ctx, path, &ro, &neutral, NULL));
    CHECK_OK(ctx, elsa_synth_ict_compose(ctx, s, w1, ELSA_SYNTH_NEUTRAL, 0, X));
    assert_memory_equal(X, neutral->X, n3 * sizeof *X);
    CHECK_OK(ctx, elsa_synth_ict_compose(ctx, s, NULL, ELSA_SYNTH_HAPPY, 0, X));
    assert_memory_equal(X, neutral->X, n3 * sizeof *X);
    /* w = e_3 gives identity003.obj (to rounding of (id - n) + n) */
    w1[3] = 1;
    snprintf(path, sizeof path, "%s/identity003.obj", dir);
    elsa_mesh *id3 = NULL;
    CHECK_OK(ctx, elsa_mesh_read(ctx, path, &ro, &id3, NULL));
    CHECK_OK(ctx, elsa_synth_ict_compose(ctx, s, w1, ELSA_SYNTH_NEUTRAL, 0, X));
    for (size_t j = 0; j < n3; j++)
        assert_double_equal(X[j], id3->X[j], 1e-12);
    /* linearity: f(w1 + w2) - f(0) = (f(w1) - f(0)) + (f(w2) - f(0)) */
    for (int i = 0; i < nid; i++) {
        w1[i] = 0.3 * sin(i + 1.0), w2[i] = -0.7 * cos(2.0 * i);
        w12[i] = w1[i] + w2[i];
    }
    CHECK_OK(ctx, elsa_synth_ict_compose(ctx, s, w1, ELSA_SYNTH_HAPPY, 0.8, X));
    CHECK_OK(ctx, elsa_synth_ict_compose(ctx, s, w2, ELSA_SYNTH_NEUTRAL, 0, Y));
    CHECK_OK(ctx, elsa_synth_ict_compose(ctx, s, w12, ELSA_SYNTH_HAPPY, 0.8, Z));
    for (size_t j = 0; j < n3; j++)
        assert_double_equal(Z[j] - neutral->X[j], (X[j] - neutral->X[j]) + (Y[j] - neutral->X[j]),
                            1e-9);
    /* the stored meshes are the labels' weights and intensity */
    for (int32_t i = 0; i < s->n; i++) {
        for (int k = 0; k < nid; k++) {
            char key[16];
            snprintf(key, sizeof key, "w%02d", k);
            w1[k] = strtod(elsa_synth_set_label(s, i, key), NULL);
        }
        int e = elsa_synth_expression_parse(elsa_synth_set_label(s, i, "expression"));
        double ti = strtod(elsa_synth_set_label(s, i, "intensity"), NULL);
        CHECK_OK(ctx, elsa_synth_ict_compose(ctx, s, w1, e, ti, X));
        CHECK_OK(ctx, elsa_synth_set_positions(ctx, s, i, Y));
        assert_memory_equal(X, Y, n3 * sizeof *X);
        if (e != ELSA_SYNTH_NEUTRAL) {
            CHECK_OK(ctx, elsa_synth_set_positions(ctx, s, i - 1, Z)); /* its neutral */
            double dmax = 0;
            for (size_t j = 0; j < n3; j++)
                dmax = fmax(dmax, fabs(Y[j] - Z[j]));
            assert_true(dmax > 0.05);
        }
    }
    elsa_mesh_free(&neutral);
    elsa_mesh_free(&id3);
    free(X), free(Y), free(Z), free(w1), free(w2), free(w12);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shapes_valid),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_written_files_deterministic),
        cmocka_unit_test(test_icosahedron),
        cmocka_unit_test(test_barbell),
        cmocka_unit_test(test_arm),
        cmocka_unit_test(test_bend_sizes),
        cmocka_unit_test(test_torus_barrel),
        cmocka_unit_test(test_faces_labels),
        cmocka_unit_test(test_faces_big),
        cmocka_unit_test(test_bad_options),
        cmocka_unit_test(test_fault_injection),
        cmocka_unit_test(test_ict),
        cmocka_unit_test(test_ict_pack),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
