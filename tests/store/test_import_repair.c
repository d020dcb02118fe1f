/* `elsa import` of sets that a strict reading refuses: a pinched vertex
 * (--split-pinched), duplicated faces (--drop-duplicates), faces reordered
 * with some wound the other way (--reorder), and the camel poses of the
 * shared data.  argv[1] is the elsa program. */
#include "testutil.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *elsa;
static char dir[512];
static char out_text[1 << 16], err_text[1 << 16];

static int run(const char *first, ...)
{
    const char *args[64];
    int n = 0;
    args[n++] = elsa;
    va_list ap;
    va_start(ap, first);
    for (const char *a = first; a && n < 62; a = va_arg(ap, const char *))
        args[n++] = a;
    va_end(ap);
    args[n] = NULL;
    return tu_run(dir, args, out_text, sizeof out_text, err_text, sizeof err_text);
}

static void expect(int code, int want, const char *a, const char *b)
{
    assert_int_equal(code, want);
    if (a && !strstr(err_text, a) && !strstr(out_text, a))
        fail_msg("no '%s' in the output", a);
    if (b && !strstr(err_text, b) && !strstr(out_text, b))
        fail_msg("no '%s' in the output", b);
}

static char *at(const char *name)
{
    static char bufs[8][700];
    static int k;
    char *p = bufs[k++ % 8];
    snprintf(p, 700, "%s/%s", dir, name);
    return p;
}

static void write_mesh(const char *name, const elsa_mesh *m)
{
    assert_int_equal(elsa_mesh_write(NULL, at(name), m, NULL), ELSA_OK);
}

/* An icosphere with vertex q merged into vertex 0 (q shares no neighbour
 * with 0): a closed surface pinched at vertex 0, V = 41.  *q_out is q. */
static elsa_mesh *pinched_sphere(int i, int32_t *q_out)
{
    elsa_mesh *s = tu_icosphere(1);
    tu_jitter(s, 0.013 + 0.007 * i, 900u + (uint64_t)i);
    elsa_context *ctx = elsa_context_alloc();
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t), ELSA_OK);
    int32_t q = -1;
    for (int32_t v = 1; v < s->V && q < 0; v++) {
        int shared = elsa_topology_edge(t, 0, v) >= 0;
        for (int32_t k = t->ring_start[v]; k < t->ring_start[v + 1] && !shared; k++)
            shared = elsa_topology_edge(t, 0, t->ring_vertex[k]) >= 0;
        if (!shared)
            q = v;
    }
    assert_true(q > 0);
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(ctx, s->V - 1, s->F, &m), ELSA_OK);
    for (int32_t v = 0, w = 0; v < s->V; v++)
        if (v != q)
            memcpy(m->X + 3 * w++, s->X + 3 * v, 3 * sizeof(double));
    for (int32_t k = 0; k < 3 * s->F; k++) {
        int32_t v = s->faces[k];
        m->faces[k] = v == q ? 0 : v > q ? v - 1 : v;
    }
    elsa_topology_free(&t);
    elsa_context_free(&ctx);
    elsa_mesh_free(&s);
    *q_out = q;
    return m;
}

static void pinched_vertex(void **state)
{
    (void)state;
    int32_t q = 0;
    for (int i = 0; i < 3; i++) {
        char name[64];
        snprintf(name, sizeof name, "pinched/p%d.off", i);
        elsa_mesh *m = pinched_sphere(i, &q);
        write_mesh(name, m);
        elsa_mesh_free(&m);
    }
    /* refused, counted, the option named; no store left */
    expect(run("import", "-o", at("p.h5"), at("pinched"), NULL), 2,
           "p0.off: 1 pinched vertex (vertex 0: its 10 faces form 2 fans); --split-pinched "
           "splits it into one vertex per fan",
           NULL);
    assert_int_equal(access(at("p.h5"), F_OK), -1);
    /* every other reader still refuses the file with its own message */
    expect(run("info", at("pinched/p0.off"), NULL), 2, "vertex 0", "pinched");
    expect(run("import", "-o", at("p.h5"), "--split-pinched", at("pinched/p0.off"),
               at("pinched/p1.off"), NULL),
           0, "split 1 pinched vertex into 2: V 41 -> 42, F 80 -> 80", NULL);
    expect(run("info", at("p.h5"), NULL), 0,
           "repaired on import (/topology/source): split 1 pinched vertex into 2", NULL);
    assert_non_null(strstr(out_text, "V 42  E 120  F 80"));
    assert_non_null(strstr(out_text, "genus 0"));
    expect(run("info", "--json", at("p.h5"), NULL), 0, "\"pinched_vertices\": 1", NULL);
    /* --append repairs the new mesh the same way, without the option */
    expect(run("import", "-q", "-o", at("p.h5"), "--append", at("pinched/p2.off"), NULL), 0,
           NULL, NULL);
    /* the stored row: the split copy (vertex 41) sits where file vertex 0 is */
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_open(ctx, at("p.h5"), ELSA_STORE_READ, NULL, &s), ELSA_OK);
    assert_int_equal(elsa_store_N(s), 3);
    const elsa_manifold *src = elsa_store_source(s);
    assert_non_null(src);
    assert_int_equal(src->source_V, 41);
    assert_int_equal(src->vertex_source[41], 0);
    double *X = malloc(sizeof(double) * 3 * 42);
    assert_int_equal(elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, 2, X), ELSA_OK);
    elsa_mesh *p2 = pinched_sphere(2, &q);
    assert_memory_equal(X + 3 * 41, p2->X, 3 * sizeof(double));
    assert_memory_equal(X, p2->X, 3 * 41 * sizeof(double));
    elsa_mesh_free(&p2);
    free(X);
    elsa_store_close(&s);
    /* the store's mean embeds */
    expect(run("mean", at("p.h5"), "-q", "-o", at("pmean.obj"), NULL), 0, NULL, NULL);
    elsa_mesh *mean = NULL;
    assert_int_equal(elsa_mesh_read(ctx, at("pmean.obj"), NULL, &mean, NULL), ELSA_OK);
    assert_int_equal(mean->V, 42);
    elsa_mesh_free(&mean);
    /* a mesh with the repaired connectivity is another connectivity to this store */
    expect(run("export", at("p.h5"), "--row", "p0", "-o", at("p0-repaired.obj"), NULL), 0, NULL,
           NULL);
    expect(run("import", "-o", at("p.h5"), "--append", at("p0-repaired.obj"), NULL), 2,
           "template file (before its repair) has V 41 and F 80", NULL);
    elsa_context_free(&ctx);
}

/* A tetrahedron-like closed mesh (an octahedron) with a two-sided fin on
 * its edge (0, 2) and face 3 listed again: three faces dropped, the fin's
 * apex removed. */
static elsa_mesh *with_duplicates(int i)
{
    elsa_mesh *o = tu_octahedron(), *m = NULL;
    tu_jitter(o, 0.021 + 0.003 * i, 70u + (uint64_t)i);
    assert_int_equal(elsa_mesh_alloc(NULL, 7, 11, &m), ELSA_OK);
    memcpy(m->X, o->X, sizeof(double) * 18);
    m->X[18] = 0.3 + 0.01 * i;
    m->X[19] = 0.4;
    m->X[20] = 0.5;
    memcpy(m->faces, o->faces, sizeof(int32_t) * 24);
    const int32_t extra[9] = {0, 2, 6, 2, 0, 6, 3, 0, 4};
    memcpy(m->faces + 24, extra, sizeof extra);
    elsa_mesh_free(&o);
    return m;
}

static void duplicated_faces(void **state)
{
    (void)state;
    for (int i = 0; i < 3; i++) {
        char name[64];
        snprintf(name, sizeof name, "dups/d%d.obj", i);
        elsa_mesh *m = with_duplicates(i);
        write_mesh(name, m);
        elsa_mesh_free(&m);
    }
    expect(run("import", "-o", at("d.h5"), at("dups"), NULL), 2,
           "d0.obj: 2 duplicated faces (face 9 repeats face 8 with the opposite winding, ...); "
           "--drop-duplicates drops them",
           NULL);
    expect(run("info", at("dups/d0.obj"), NULL), 2, "duplicated face", NULL);
    expect(run("import", "-o", at("d.h5"), "--drop-duplicates", "--json", at("dups"), NULL), 0,
           "\"dropped_faces\": 3", "\"removed_vertices\": 1");
    assert_non_null(strstr(out_text, "\"duplicated_faces\": 2"));
    assert_non_null(strstr(out_text, "\"V\": 6"));
    assert_non_null(strstr(out_text, "\"F\": 8"));
    expect(run("import", "-f", "-o", at("d.h5"), "--drop-duplicates", at("dups"), NULL), 0,
           "dropped 3 faces (2 duplicated), removed 1 vertex only they used: V 7 -> 6, F 11 -> 8",
           NULL);
    /* the provenance says which repairs were asked for */
    expect(run("info", at("d.h5"), NULL), 0, "drop_duplicates=1 split_pinched=0", NULL);
    /* export gives the repaired mesh: a closed octahedron */
    expect(run("export", at("d.h5"), "--row", "d1", "-o", at("d1.off"), NULL), 0, NULL, NULL);
    expect(run("info", at("d1.off"), NULL), 0, "V 6  E 12  F 8", NULL);
}

/* The template's faces shuffled (a fixed permutation), rotated, and 7 of
 * them wound the other way: a mesh OpenMesh and the strict reader refuse
 * for inconsistent orientation. */
static void rewound_faces(void **state)
{
    (void)state;
    elsa_mesh *a = tu_icosphere(2), *b = NULL;
    tu_jitter(a, 0.011, 5);
    write_mesh("rewound/a.obj", a);
    assert_int_equal(elsa_mesh_copy(NULL, a, &b), ELSA_OK);
    tu_jitter(b, 0.017, 6);
    const int32_t F = a->F;
    int32_t rotated = 0, reversed = 0;
    for (int32_t f = 0; f < F; f++) {
        int32_t g = (int32_t)(((int64_t)f * 37 + 11) % F); /* 37 is prime to F = 320 */
        int32_t *q = b->faces + 3 * f;
        const int32_t *p = a->faces + 3 * g;
        if (f % 41 == 3) { /* wound the other way */
            q[0] = p[0];
            q[1] = p[2];
            q[2] = p[1];
            reversed++;
        } else if (f % 5 == 1) {
            q[0] = p[1];
            q[1] = p[2];
            q[2] = p[0];
            rotated++;
        } else {
            memcpy(q, p, 3 * sizeof *q);
        }
    }
    assert_int_equal(reversed, 8);
    write_mesh("rewound/b.obj", b);
    expect(run("info", at("rewound/b.obj"), NULL), 2, "inconsistent orientation", NULL);
    expect(run("import", "-o", at("r.h5"), at("rewound/a.obj"), at("rewound/b.obj"), NULL), 2,
           "b.obj: face 0 is", "--reorder matches it");
    expect(run("import", "-o", at("r.h5"), "--reorder", at("rewound/a.obj"),
               at("rewound/b.obj"), NULL),
           0, "faces matched to the template: 320 at another index, 63 rotated, 8 with the "
              "opposite winding",
           NULL);
    expect(run("import", "-f", "-o", at("r.h5"), "--reorder", "--json", at("rewound/a.obj"),
               at("rewound/b.obj"), NULL),
           0, "\"faces_reversed\": 8", "\"faces_rotated\": 63");
    /* the row is b's positions with a's faces */
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_open(ctx, at("r.h5"), ELSA_STORE_READ, NULL, &s), ELSA_OK);
    assert_null(elsa_store_source(s));
    double *X = malloc(sizeof(double) * 3 * (size_t)b->V);
    assert_int_equal(elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, 1, X), ELSA_OK);
    assert_memory_equal(X, b->X, sizeof(double) * 3 * (size_t)b->V);
    assert_memory_equal(elsa_store_topology(s)->faces, a->faces, sizeof(int32_t) * 3 * (size_t)F);
    free(X);
    elsa_store_close(&s);
    /* a template that is itself wound inconsistently is refused, named */
    expect(run("import", "-o", at("r2.h5"), "--reorder", at("rewound/b.obj"), NULL), 2,
           "not usable as the template", "inconsistent orientation");
    elsa_context_free(&ctx);
    elsa_mesh_free(&a);
    elsa_mesh_free(&b);
}

/* A store whose /topology/source disagrees with its faces is refused at
 * open, the dataset named. */
static void damaged_source(void **state)
{
    (void)state;
    expect(run("import", "-q", "-o", at("dmg.h5"), "--drop-duplicates", at("dups"), NULL), 0,
           NULL, NULL);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(at("dmg.h5"), H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t d = H5Dopen2(f, "/topology/source/vertex", H5P_DEFAULT);
    assert_true(d >= 0);
    int32_t v[6];
    assert_true(H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0);
    int32_t x = v[1];
    v[1] = v[2];
    v[2] = x;
    assert_true(H5Dwrite(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0);
    H5Dclose(d);
    H5Fclose(f);
    expect(run("info", at("dmg.h5"), NULL), 2, "dmg.h5: /topology/source: face", NULL);
    expect(run("import", "-o", at("dmg.h5"), "--append", at("dups/d0.obj"), NULL), 2,
           "/topology/source", NULL);
}

/* The camel poses of the shared data: 14 duplicated faces and, once they
 * are dropped, 5 pinched vertices. */
static void camel_poses(void **state)
{
    (void)state;
    char camel[600];
    TU_REQUIRE_DATA("camel-poses", camel);
    expect(run("import", "-o", at("camel.h5"), camel, NULL), 2,
           "camel-01.obj: 14 duplicated faces (face 12585 repeats face 12580 with the opposite "
           "winding, ...) and, once they are dropped, 5 pinched vertices",
           "--drop-duplicates --split-pinched repair them");
    expect(run("import", "-o", at("camel.h5"), "--drop-duplicates", "--split-pinched", "--json",
               camel, NULL),
           0, "\"N\": 11", "\"dropped_faces\": 28");
    assert_non_null(strstr(out_text, "\"V\": 21890"));
    assert_non_null(strstr(out_text, "\"F\": 43786"));
    assert_non_null(strstr(out_text, "\"removed_vertices\": 2"));
    assert_non_null(strstr(out_text, "\"pinched_vertices\": 5"));
    assert_non_null(strstr(out_text, "\"source_V\": 21887"));
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_import_repair PATH/TO/elsa\n");
        return 1;
    }
    elsa = argv[1];
    tu_tmpdir(dir, sizeof dir);
    mkdir(at("pinched"), 0755);
    mkdir(at("dups"), 0755);
    mkdir(at("rewound"), 0755);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pinched_vertex),
        cmocka_unit_test(duplicated_faces),
        cmocka_unit_test(rewound_faces),
        cmocka_unit_test(damaged_source),
        cmocka_unit_test(camel_poses),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tu_rmdir_all(dir);
    return rc;
}
