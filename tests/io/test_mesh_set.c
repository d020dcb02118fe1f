/* Tests of lib/io/mesh_set: a set of one connectivity read from files or
 * added one by one, every refusal provoked on purpose, allocation failures. */
#include "testutil.h"

#include <stdio.h>
#include <string.h>

static void write_mesh(const char *dir, const char *name, const elsa_mesh *m, char *path,
                       size_t size)
{
    int n = snprintf(path, size, "%s/%s", dir, name);
    assert_true(n > 0 && (size_t)n < size);
    assert_int_equal(elsa_mesh_write(NULL, path, m, NULL), ELSA_OK);
}

/* The tetrahedron moved by 2.385 along x, scaled by 1.37: same faces. */
static elsa_mesh *moved_tetrahedron(void)
{
    elsa_mesh *m = tu_tetrahedron();
    for (int32_t c = 0; c < 3 * m->V; c++)
        m->X[c] = 1.37 * m->X[c] + (c % 3 == 0 ? 2.385 : 0);
    return m;
}

/* The tetrahedron with faces 0 and 1 swapped: the same surface, another
 * face list, first different at face 0. */
static elsa_mesh *reordered_tetrahedron(void)
{
    elsa_mesh *m = tu_tetrahedron();
    for (int k = 0; k < 3; k++) {
        int32_t a = m->faces[k];
        m->faces[k] = m->faces[3 + k];
        m->faces[3 + k] = a;
    }
    return m;
}

typedef struct files {
    char dir[4096], a[4200], b[4200], reordered[4200], octa[4200], missing[4200];
} files;

static void make_files(files *f)
{
    tu_tmpdir(f->dir, sizeof f->dir);
    elsa_mesh *a = tu_tetrahedron(), *b = moved_tetrahedron(), *r = reordered_tetrahedron();
    elsa_mesh *o = tu_octahedron();
    write_mesh(f->dir, "a.obj", a, f->a, sizeof f->a);
    write_mesh(f->dir, "b.off", b, f->b, sizeof f->b);
    write_mesh(f->dir, "reordered.obj", r, f->reordered, sizeof f->reordered);
    write_mesh(f->dir, "octa.ply", o, f->octa, sizeof f->octa);
    snprintf(f->missing, sizeof f->missing, "%s/missing.obj", f->dir);
    elsa_mesh_free(&a);
    elsa_mesh_free(&b);
    elsa_mesh_free(&r);
    elsa_mesh_free(&o);
}

static void expect_refused(elsa_context *ctx, int K, const char *const *paths,
                           const elsa_topology *ref, const char *ref_name, int status,
                           const char *want)
{
    elsa_mesh_set *s = NULL;
    assert_int_equal(elsa_mesh_set_read(ctx, K, paths, NULL, ref, ref_name, &s), status);
    assert_null(s);
    const char *msg = elsa_context_message(ctx);
    if (!strstr(msg, want))
        fail_msg("message '%s' lacks '%s'", msg, want);
    elsa_context_clear(ctx);
}

static void test_good_set(void **state)
{
    (void)state;
    files f;
    make_files(&f);
    elsa_context *ctx = elsa_context_alloc();
    const char *paths[3] = {f.a, f.b, f.a};
    elsa_mesh_set *s = NULL;
    assert_int_equal(elsa_mesh_set_read(ctx, 3, paths, NULL, NULL, NULL, &s), ELSA_OK);
    assert_int_equal(s->K, 3);
    elsa_mesh *b = moved_tetrahedron();
    for (int k = 0; k < 3; k++) {
        assert_string_equal(s->name[k], paths[k]);
        assert_ptr_equal(s->X[k], s->mesh[k]->X);
        assert_int_equal(s->mesh[k]->V, 4);
        assert_memory_equal(s->mesh[k]->faces, s->mesh[0]->faces, 12 * sizeof(int32_t));
    }
    for (int c = 0; c < 12; c++)
        assert_double_equal(s->X[1][c], b->X[c], 1e-12);
    /* against a topology: the tetrahedron's own */
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, b->V, b->F, b->faces, &t), ELSA_OK);
    elsa_mesh_set_free(&s);
    assert_null(s);
    elsa_mesh_set_free(&s); /* NULL-safe */
    assert_int_equal(elsa_mesh_set_read(ctx, 2, paths, NULL, t, "the store", &s), ELSA_OK);
    assert_int_equal(s->K, 2);
    elsa_mesh_set_free(&s);
    elsa_topology_free(&t);
    elsa_mesh_free(&b);
    elsa_context_free(&ctx);
    tu_rmdir_all(f.dir);
}

static void test_other_connectivity(void **state)
{
    (void)state;
    files f;
    make_files(&f);
    elsa_context *ctx = elsa_context_alloc();
    char want[9000];
    const char *reordered[2] = {f.a, f.reordered};
    snprintf(want, sizeof want, "%s: connectivity differs from %s first at face 0: (0 3 1) "
             "instead of (0 1 2)", f.reordered, f.a);
    expect_refused(ctx, 2, reordered, NULL, NULL, ELSA_EINPUT, want);
    const char *octa[3] = {f.a, f.b, f.octa};
    snprintf(want, sizeof want, "%s: has V 6 F 8, %s has V 4 F 4: the inputs must share one "
             "connectivity", f.octa, f.a);
    expect_refused(ctx, 3, octa, NULL, NULL, ELSA_EINPUT, want);
    /* against a topology, named as given */
    elsa_mesh *a = tu_tetrahedron();
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, a->V, a->F, a->faces, &t), ELSA_OK);
    snprintf(want, sizeof want, "%s: has V 6 F 8, the store has V 4 F 4", f.octa);
    expect_refused(ctx, 1, octa + 2, t, "the store", ELSA_EINPUT, want);
    snprintf(want, sizeof want, "%s: connectivity differs from the store first at face 0",
             f.reordered);
    expect_refused(ctx, 1, reordered + 1, t, "the store", ELSA_EINPUT, want);
    elsa_topology_free(&t);
    elsa_mesh_free(&a);
    elsa_context_free(&ctx);
    tu_rmdir_all(f.dir);
}

static void test_missing_and_usage(void **state)
{
    (void)state;
    files f;
    make_files(&f);
    elsa_context *ctx = elsa_context_alloc();
    char want[9000];
    const char *paths[3] = {f.a, f.missing, f.octa};
    snprintf(want, sizeof want, "%s: cannot open: No such file or directory", f.missing);
    expect_refused(ctx, 3, paths, NULL, NULL, ELSA_EIO, want);
    expect_refused(ctx, 0, paths, NULL, NULL, ELSA_EUSAGE, "need >= 1");
    expect_refused(ctx, 1, NULL, NULL, NULL, ELSA_EUSAGE, "no paths");
    elsa_topology *t = NULL;
    elsa_mesh *a = tu_tetrahedron();
    assert_int_equal(elsa_topology_alloc(ctx, a->V, a->F, a->faces, &t), ELSA_OK);
    expect_refused(ctx, 1, paths, t, NULL, ELSA_EUSAGE, "needs a name");
    /* adding: ownership passes in every case */
    elsa_mesh_set *s = NULL;
    assert_int_equal(elsa_mesh_set_alloc(ctx, 1, NULL, NULL, &s), ELSA_OK);
    assert_int_equal(elsa_mesh_set_add(ctx, s, "first", &a), ELSA_OK);
    assert_null(a);
    elsa_mesh *b = tu_tetrahedron();
    assert_int_equal(elsa_mesh_set_add(ctx, s, "second", &b), ELSA_EUSAGE);
    assert_null(b);
    assert_non_null(strstr(elsa_context_message(ctx), "full"));
    elsa_mesh_set_free(&s);
    assert_int_equal(elsa_mesh_set_alloc(ctx, 2, NULL, NULL, &s), ELSA_OK);
    elsa_mesh *o = tu_octahedron(), *r = reordered_tetrahedron();
    assert_int_equal(elsa_mesh_set_add(ctx, s, "octa", &o), ELSA_OK);
    assert_int_equal(elsa_mesh_set_add(ctx, s, "tetra", &r), ELSA_EINPUT);
    assert_null(r);
    assert_non_null(strstr(elsa_context_message(ctx), "tetra: has V 4 F 4, octa has V 6 F 8"));
    assert_int_equal(s->K, 1);
    elsa_mesh_set_free(&s);
    elsa_topology_free(&t);
    elsa_context_free(&ctx);
    tu_rmdir_all(f.dir);
}

static void test_allocation_failures(void **state)
{
    (void)state;
    files f;
    make_files(&f);
    elsa_context *ctx = elsa_context_alloc();
    const char *paths[2] = {f.a, f.b};
    elsa_mesh_set *s = NULL;
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_mesh_set_read(ctx, 2, paths, NULL, NULL, NULL, &s), ELSA_OK);
    elsa_mesh_set_free(&s);
    long n = elsa_context_fail_allocation(ctx, 0, 0);
    assert_true(n >= 1);
    for (long k = 1; k <= n; k++) {
        elsa_context_fail_allocation(ctx, k, 1);
        int rc = elsa_mesh_set_read(ctx, 2, paths, NULL, NULL, NULL, &s);
        if (rc != ELSA_ENOMEM)
            fail_msg("allocation %ld of %ld failing: %s", k, n, elsa_context_message(ctx));
        assert_null(s);
    }
    elsa_context_fail_allocation(ctx, 0, 0);
    elsa_context_free(&ctx);
    tu_rmdir_all(f.dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_set),
        cmocka_unit_test(test_other_connectivity),
        cmocka_unit_test(test_missing_and_usage),
        cmocka_unit_test(test_allocation_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
