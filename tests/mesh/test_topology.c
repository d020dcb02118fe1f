/* Topology facts on known meshes, and every refusal of bad input. */
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

static elsa_topology *topo_of(const elsa_mesh *m)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_topology *t = NULL;
    int rc = elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t);
    if (rc)
        print_message("unexpected: %s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    elsa_context_free(&ctx);
    return t;
}

/* Is (a, b, c) a face of t up to cyclic rotation? */
static int has_face(const elsa_topology *t, int32_t a, int32_t b, int32_t c)
{
    for (int32_t f = 0; f < t->F; f++)
        for (int r = 0; r < 3; r++) {
            const int32_t *v = t->faces + 3 * f;
            if (v[r] == a && v[(r + 1) % 3] == b && v[(r + 2) % 3] == c)
                return 1;
        }
    return 0;
}

/* The invariants every topology must satisfy, checked exhaustively. */
static void check_invariants(const elsa_topology *t)
{
    for (int32_t e = 0; e < t->E; e++) {
        int32_t a = t->edges[2 * e], b = t->edges[2 * e + 1];
        assert_true(a < b);
        if (e > 0) { /* strictly sorted by (a, b) */
            int32_t pa = t->edges[2 * e - 2], pb = t->edges[2 * e - 1];
            assert_true(pa < a || (pa == a && pb < b));
        }
        assert_int_equal(elsa_topology_edge(t, a, b), e);
        assert_int_equal(elsa_topology_edge(t, b, a), e);
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        if (f1 >= 0) { /* f1 runs a -> b */
            int32_t c = -1;
            for (int k = 0; k < 3; k++)
                if (t->faces[3 * f1 + k] == a && t->faces[3 * f1 + (k + 1) % 3] == b)
                    c = k;
            assert_true(c >= 0);
        }
        if (f2 >= 0) {
            int32_t c = -1;
            for (int k = 0; k < 3; k++)
                if (t->faces[3 * f2 + k] == b && t->faces[3 * f2 + (k + 1) % 3] == a)
                    c = k;
            assert_true(c >= 0);
        }
        assert_true(f1 >= 0 || f2 >= 0);
    }
    for (int32_t f = 0; f < t->F; f++)
        for (int k = 0; k < 3; k++) {
            int32_t e = t->face_edges[3 * f + k];
            assert_int_equal(e, elsa_topology_edge(t, t->faces[3 * f + k], t->faces[3 * f + (k + 1) % 3]));
        }
    int32_t corners = 0;
    for (int32_t v = 0; v < t->V; v++) {
        int32_t d = elsa_topology_degree(t, v), s = t->ring_start[v];
        int32_t nf = t->vertex_boundary[v] ? d - 1 : d;
        corners += nf;
        for (int32_t i = 0; i < nf; i++) {
            int32_t w0 = t->ring_vertex[s + i], w1 = t->ring_vertex[s + (i + 1) % d];
            assert_true(has_face(t, v, w0, w1));
            int32_t f = t->ring_face[s + i];
            assert_true(f >= 0);
            assert_int_equal(t->ring_edge[s + i], elsa_topology_edge(t, v, w0));
        }
        if (t->vertex_boundary[v]) {
            assert_int_equal(t->ring_face[s + d - 1], -1);
            assert_false(elsa_topology_edge_interior(t, t->ring_edge[s]));
            assert_false(elsa_topology_edge_interior(t, t->ring_edge[s + d - 1]));
        } else { /* interior rings start at the lowest neighbour */
            for (int32_t i = 1; i < d; i++)
                assert_true(t->ring_vertex[s] < t->ring_vertex[s + i]);
        }
    }
    assert_int_equal(corners, 3 * t->F);
    assert_int_equal(t->euler, t->V - t->E + t->F);
}

static void expect_counts(const elsa_mesh *m, int32_t V, int32_t E, int32_t F, int32_t comps,
                          int32_t loops, int32_t genus, int32_t bverts)
{
    elsa_topology *t = topo_of(m);
    check_invariants(t);
    assert_int_equal(t->V, V);
    assert_int_equal(t->E, E);
    assert_int_equal(t->F, F);
    assert_int_equal(t->n_components, comps);
    assert_int_equal(t->n_boundary_loops, loops);
    assert_int_equal(t->genus, genus);
    assert_int_equal(t->n_boundary_vertices, bverts);
    elsa_topology_free(&t);
    assert_null(t);
}

static void test_tetrahedron(void **s)
{
    (void)s;
    elsa_mesh *m = tu_tetrahedron();
    expect_counts(m, 4, 6, 4, 1, 0, 0, 0);
    elsa_topology *t = topo_of(m);
    /* edges in (a, b) order */
    const int32_t want[12] = {0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3};
    assert_memory_equal(t->edges, want, sizeof want);
    assert_int_equal(t->euler, 2);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

static void test_icosahedron_rings(void **s)
{
    (void)s;
    elsa_mesh *m = tu_icosahedron();
    expect_counts(m, 12, 30, 20, 1, 0, 0, 0);
    elsa_topology *t = topo_of(m);
    for (int32_t v = 0; v < 12; v++)
        assert_int_equal(elsa_topology_degree(t, v), 5);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    m = tu_icosphere(3);
    expect_counts(m, 642, 1920, 1280, 1, 0, 0, 0);
    elsa_mesh_free(&m);
}

static void test_torus_genus_one(void **s)
{
    (void)s;
    elsa_mesh *m = tu_torus(12, 8, 2.0, 0.7);
    expect_counts(m, 96, 288, 192, 1, 0, 1, 0);
    elsa_mesh_free(&m);
}

static void test_open_disk(void **s)
{
    (void)s;
    elsa_mesh *m = tu_grid(5, 4);
    int32_t V = 30, F = 40, E = 5 * 5 + 6 * 4 + 20;
    expect_counts(m, V, E, F, 1, 1, 0, 18);
    elsa_topology *t = topo_of(m);
    assert_int_equal(t->n_boundary_edges, 18);
    assert_int_equal(t->euler, 1);
    /* corner vertex 0 has faces (0,1,7) and (0,7,6): ring 1, 7, 6 */
    assert_int_equal(elsa_topology_degree(t, 0), 3);
    const int32_t ring0[3] = {1, 7, 6};
    assert_memory_equal(t->ring_vertex + t->ring_start[0], ring0, sizeof ring0);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

static void test_two_components(void **s)
{
    (void)s;
    elsa_mesh *m = tu_two_tetrahedra();
    expect_counts(m, 8, 12, 8, 2, 0, 0, 0);
    elsa_topology *t = topo_of(m);
    assert_int_equal(t->euler, 4);
    assert_int_equal(t->vertex_component[0], 0);
    assert_int_equal(t->vertex_component[7], 1);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

/* Topology of `faces` must fail with status and a message containing `needle`. */
static void expect_refusal(int32_t V, int32_t F, const int32_t *faces, int status,
                           const char *needle)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, V, F, faces, &t), status);
    assert_null(t);
    const char *msg = elsa_context_message(ctx);
    if (!strstr(msg, needle))
        print_message("message '%s' lacks '%s'\n", msg, needle);
    assert_non_null(strstr(msg, needle));
    elsa_context_free(&ctx);
}

static void test_refusals(void **s)
{
    (void)s;
    const int32_t tet[12] = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
    expect_refusal(4, 0, tet, ELSA_EINPUT, "no faces");
    expect_refusal(3, 4, tet, ELSA_EINPUT, "face 1: vertex index 3 out of range 0..2");
    const int32_t rep[6] = {0, 1, 2, 0, 2, 2};
    expect_refusal(3, 2, rep, ELSA_EINPUT, "face 1: repeats a vertex");
    const int32_t dup[9] = {0, 1, 2, 3, 1, 0, 2, 0, 1};
    expect_refusal(4, 3, dup, ELSA_EINPUT, "faces 0 and 2: duplicated");
    /* three faces on edge (0, 1) */
    const int32_t fin[9] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    expect_refusal(5, 3, fin, ELSA_EINPUT, "edge (0, 1): shared by more than two faces");
    /* faces 0 and 1 both run 0 -> 1 */
    const int32_t flip[6] = {0, 1, 2, 0, 1, 3};
    expect_refusal(4, 2, flip, ELSA_EINPUT, "edge (0, 1): faces 0 and 1 both run 0 -> 1");
    /* bow tie: two triangles sharing vertex 0 only */
    const int32_t bow[6] = {0, 1, 2, 0, 3, 4};
    expect_refusal(5, 2, bow, ELSA_EINPUT, "vertex 0: non-manifold (pinched)");
    /* two closed tetrahedra sharing vertex 0 */
    const int32_t pin[24] = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2,
                             0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5};
    expect_refusal(7, 8, pin, ELSA_EINPUT, "vertex 0: non-manifold (pinched)");
    expect_refusal(5, 4, tet, ELSA_EINPUT, "vertex 4: used by no face");
    expect_refusal(-1, 4, tet, ELSA_EUSAGE, "invalid sizes");
}

/* Every allocation failure inside elsa_topology_alloc returns ELSA_ENOMEM
 * and leaks nothing (the sanitizer build checks the leaks). */
static void test_allocation_failures(void **s)
{
    (void)s;
    elsa_mesh *m = tu_icosphere(1);
    elsa_context *ctx = elsa_context_alloc();
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t), ELSA_OK);
    elsa_topology_free(&t);
    long n = elsa_context_fail_allocation(ctx, 0, 0);
    assert_true(n > 5);
    for (long i = 1; i <= n; i++) {
        elsa_context_fail_allocation(ctx, i, 0);
        assert_int_equal(elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t), ELSA_ENOMEM);
        assert_null(t);
    }
    elsa_context_fail_allocation(ctx, 0, 0);
    elsa_context_free(&ctx);
    elsa_mesh_free(&m);
}

static void test_real_meshes(void **s)
{
    (void)s;
    char path[4096];
    TU_REQUIRE_DATA("spot/spot.obj", path);
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_read(ctx, path, NULL, &m, NULL), ELSA_OK);
    elsa_topology *t = topo_of(m);
    check_invariants(t);
    assert_int_equal(t->genus, 0);
    assert_int_equal(t->n_boundary_loops, 0);
    assert_int_equal(t->E, 3 * t->V - 6);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tetrahedron),
        cmocka_unit_test(test_icosahedron_rings),
        cmocka_unit_test(test_torus_genus_one),
        cmocka_unit_test(test_open_disk),
        cmocka_unit_test(test_two_components),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_allocation_failures),
        cmocka_unit_test(test_real_meshes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
