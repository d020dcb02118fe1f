/* `elsa import`, `elsa export` and `elsa info` on stores, run as the user
 * runs them.  argv[1] is the elsa program. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *elsa;
static char dir[512];
static char out_text[1 << 16], err_text[1 << 16];

/* Runs elsa with the NULL-terminated arguments; returns its exit code and
 * keeps its stdout and stderr in out_text and err_text. */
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
    if (a)
        assert_non_null(strstr(err_text, a));
    if (b)
        assert_non_null(strstr(err_text, b));
}

static char *at(const char *name)
{
    static char bufs[8][700];
    static int k;
    char *p = bufs[k++ % 8];
    snprintf(p, 700, "%s/%s", dir, name);
    return p;
}

static elsa_mesh *shape(int i)
{
    elsa_mesh *m = tu_icosphere(1);
    tu_jitter(m, 0.0417 + 0.011 * i, 500u + (uint64_t)i);
    return m;
}

static void write_mesh(const char *name, const elsa_mesh *m)
{
    assert_int_equal(elsa_mesh_write(NULL, at(name), m, NULL), ELSA_OK);
}

static void test_cli(void **state)
{
    (void)state;
    tu_tmpdir(dir, sizeof dir);
    mkdir(at("meshes"), 0755);
    mkdir(at("more"), 0755);
    const char *names[] = {"meshes/b.obj", "meshes/a.obj", "meshes/d.off", "meshes/c.ply"};
    for (int i = 0; i < 4; i++) {
        elsa_mesh *m = shape(i);
        write_mesh(names[i], m);
        elsa_mesh_free(&m);
    }
    tu_write_file(at("meshes/notes.txt"), "not a mesh\n");
    char store[700], s2[700];
    snprintf(store, sizeof store, "%s", at("space.h5"));
    snprintf(s2, sizeof s2, "%s", at("other.h5"));

    /* help, usage */
    expect(run("import", "--help", NULL), 0, NULL, NULL);
    assert_non_null(strstr(out_text, "--append"));
    expect(run("export", "--help", NULL), 0, NULL, NULL);
    expect(run("import", at("meshes"), NULL), 1, "-o STORE", NULL);

    /* labels: with and without extension; a line for every mesh but one */
    tu_write_file(at("labels.csv"), "name,group,subject\na.obj,x,s1\nb,y,s1\nc,x,s2\n");
    expect(run("import", "-q", "-o", store, "--labels", at("labels.csv"), at("meshes"), NULL), 0,
           NULL, NULL);
    expect(run("info", store, NULL), 0, NULL, NULL);
    assert_non_null(strstr(out_text, "N 4 shapes"));
    assert_non_null(strstr(out_text, "group (3 values): (unset) 1, x 2, y 1"));
    assert_non_null(strstr(out_text, "subject (3 values): (unset) 1, s1 2, s2 1"));
    assert_non_null(strstr(out_text, "rows: a ... d"));
    expect(run("info", "--json", store, NULL), 0, NULL, NULL);
    assert_non_null(strstr(out_text, "\"N\": 4"));
    assert_non_null(strstr(out_text, "\"group\": {\"\": 1, \"x\": 2, \"y\": 1}"));

    /* an existing store is not replaced without --force */
    expect(run("import", "-o", store, at("meshes"), NULL), 1, "exists", "--append");

    /* label CSV errors leave no store behind */
    tu_write_file(at("bad.csv"), "name,group\na,x\nzzz,y\n");
    expect(run("import", "-o", s2, "--labels", at("bad.csv"), at("meshes"), NULL), 2, "line 3",
           "'zzz' names no mesh");
    tu_write_file(at("bad.csv"), "name,group\na,x,extra\n");
    expect(run("import", "-o", s2, "--labels", at("bad.csv"), at("meshes"), NULL), 2, "line 2",
           "fields");
    tu_write_file(at("bad.csv"), "name,group\na,x\nb,y\na,z\n");
    expect(run("import", "-o", s2, "--labels", at("bad.csv"), at("meshes"), NULL), 2, "line 4",
           "repeats line 2");
    assert_int_equal(access(s2, F_OK), -1);

    /* connectivity: a face listed from another corner, then --reorder */
    elsa_mesh *m = shape(7);
    int32_t *f = m->faces + 3 * 5, x = f[0];
    f[0] = f[1];
    f[1] = f[2];
    f[2] = x;
    write_mesh("more/rot.obj", m);
    expect(run("import", "-o", s2, at("meshes/a.obj"), at("more/rot.obj"), NULL), 2, "rot.obj",
           "face 5 is");
    assert_int_equal(access(s2, F_OK), -1);
    expect(run("import", "-q", "--reorder", "-o", s2, at("meshes/a.obj"), at("more/rot.obj"),
               NULL),
           0, NULL, NULL);
    elsa_mesh_free(&m);
    /* another vertex count */
    elsa_mesh *g = tu_grid(4, 4);
    write_mesh("more/grid.obj", g);
    elsa_mesh_free(&g);
    expect(run("import", "-o", at("x.h5"), at("meshes/a.obj"), at("more/grid.obj"), NULL), 2,
           "grid.obj", "has V");
    /* a non-manifold template: an edge with three faces */
    tu_write_file(at("more/fin.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                                      "f 1 2 3\nf 2 1 4\nf 1 2 5\n");
    expect(run("import", "-o", at("x.h5"), at("more/fin.obj"), NULL), 2, "fin.obj", NULL);
    assert_int_equal(access(at("x.h5"), F_OK), -1);
    /* a template with a vertex no face uses: elsa_topology_alloc's message */
    tu_write_file(at("more/loose.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\n"
                                        "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    expect(run("import", "-o", at("x.h5"), at("more/loose.obj"), NULL), 2, "loose.obj",
           "vertex 4");
    /* the same row name twice */
    elsa_mesh *a2 = shape(1);
    write_mesh("more/a.ply", a2);
    elsa_mesh_free(&a2);
    expect(run("import", "-o", at("x.h5"), at("meshes"), at("more/a.ply"), NULL), 2,
           "same row name 'a'", NULL);

    /* --append: a failing append changes nothing; a good one adds rows */
    elsa_mesh *e = shape(4);
    write_mesh("more/e.obj", e);
    expect(run("import", "--append", "-o", store, at("more/e.obj"), at("more/grid.obj"), NULL), 2,
           "grid.obj", NULL);
    expect(run("info", store, NULL), 0, NULL, NULL);
    assert_non_null(strstr(out_text, "N 4 shapes"));
    expect(run("import", "--append", "-o", store, at("meshes/a.obj"), NULL), 2,
           "already in", NULL);
    tu_write_file(at("list.txt"), "# one mesh\nmore/e.obj\n\n");
    tu_write_file(at("more.csv"), "name,group\ne,z\nd,x\n");
    expect(run("import", "--append", "--json", "-o", store, "--list", at("list.txt"), "--labels",
               at("more.csv"), NULL),
           0, NULL, NULL);
    assert_non_null(strstr(out_text, "\"added\": 1, \"N\": 5"));
    expect(run("info", store, NULL), 0, NULL, NULL);
    assert_non_null(strstr(out_text, "N 5 shapes"));
    assert_non_null(strstr(out_text, "group (3 values): x 3, y 1, z 1"));
    assert_non_null(strstr(out_text, "update_001:"));

    /* export: the mesh (bit-exact through OBJ with 17 digits), lengths */
    expect(run("export", store, "--row", "e", "-o", at("e_back.obj"), NULL), 0, NULL, NULL);
    elsa_mesh *back = NULL;
    assert_int_equal(elsa_mesh_read(NULL, at("e_back.obj"), NULL, &back, NULL), ELSA_OK);
    assert_int_equal(elsa_mesh_same_connectivity(back, e, NULL), 0);
    assert_memory_equal(back->X, e->X, sizeof(double) * 3 * (size_t)e->V);
    elsa_mesh_free(&back);
    expect(run("export", store, "--lengths", "--row", "4", "-o", at("e.txt"), NULL), 0, NULL,
           NULL);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, e->V, e->F, e->faces, &t), ELSA_OK);
    double *L = malloc(sizeof(double) * (size_t)t->E);
    elsa_mesh_edge_lengths(t, e->X, L);
    FILE *fl = fopen(at("e.txt"), "r");
    assert_non_null(fl);
    int32_t k = 0;
    double v;
    while (fscanf(fl, "%lf", &v) == 1) {
        assert_true(k < t->E);
        assert_true(v == L[k]);
        k++;
    }
    fclose(fl);
    assert_int_equal(k, t->E);
    expect(run("export", store, "--bending", "--row", "a", NULL), 0, NULL, NULL);
    assert_non_null(strchr(out_text, '\n'));
    expect(run("export", store, "--row", "nobody", "-o", at("n.obj"), NULL), 2,
           "no row named 'nobody'", NULL);
    expect(run("export", store, "--row", "9", "-o", at("n.obj"), NULL), 2, "no such index",
           NULL);
    /* a result written through the library, exported as text */
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_open(ctx, store, ELSA_STORE_UPDATE, NULL, &s), ELSA_OK);
    int64_t dims[2] = {2, 3};
    double M[6] = {1.5, 2.25, -3, 4, 5e-3, 6};
    assert_int_equal(elsa_store_result_write(ctx, s, "pca", "modes", 2, dims, M), ELSA_OK);
    assert_int_equal(elsa_store_attr_set(ctx, s, "/results/pca", "note", "two modes"), ELSA_OK);
    assert_int_equal(elsa_store_commit(ctx, &s), ELSA_OK);
    elsa_context_free(&ctx);
    expect(run("export", store, "--result", "pca/modes", NULL), 0, NULL, NULL);
    assert_string_equal(out_text, "1.5,2.25,-3\n4,0.0050000000000000001,6\n");
    expect(run("export", store, "--result", "pca/modes", "--row", "1", NULL), 0, NULL, NULL);
    assert_string_equal(out_text, "4\n0.0050000000000000001\n6\n");
    expect(run("export", store, "--result", "pca/nothing", NULL), 2, "no result", NULL);
    expect(run("info", store, NULL), 0, NULL, NULL);
    assert_non_null(strstr(out_text, "pca: modes [2,3]"));
    assert_non_null(strstr(out_text, "note: two modes"));

    /* not a store */
    tu_write_file(at("fake.h5"), "hello\n");
    expect(run("export", at("fake.h5"), "--row", "0", "-o", at("n.obj"), NULL), 2,
           "not an HDF5 file", NULL);
    expect(run("info", at("fake.h5"), NULL), 2, "not an HDF5 file", NULL);
    free(L);
    elsa_topology_free(&t);
    elsa_mesh_free(&e);
    tu_rmdir_all(dir);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_store_cli ELSA\n");
        return 1;
    }
    elsa = argv[1];
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_cli)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
