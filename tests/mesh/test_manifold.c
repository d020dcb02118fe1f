/* The manifold of a file's triangles: duplicated faces dropped, pinched
 * vertices split, each refusal without its option, the arrays a store keeps. */
#include "testutil.h"

#include <stdio.h>
#include <string.h>

/* faces with extra triangles appended (n of them, in extra). */
static int32_t *with_faces(const elsa_mesh *m, const int32_t *extra, int n)
{
    int32_t *f = malloc(sizeof *f * 3 * (size_t)(m->F + n));
    assert_non_null(f);
    memcpy(f, m->faces, sizeof *f * 3 * (size_t)m->F);
    if (n > 0)
        memcpy(f + 3 * m->F, extra, sizeof *f * 3 * (size_t)n);
    return f;
}

static elsa_manifold *manifold_ok(int32_t V, int32_t F, const int32_t *faces, int drop,
                                  int split, elsa_topology **t)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_manifold_options o = elsa_manifold_options_default();
    o.drop_duplicates = drop;
    o.split_pinched = split;
    elsa_manifold *m = NULL;
    int rc = elsa_manifold_alloc(ctx, V, F, faces, &o, &m, t, NULL);
    if (rc)
        print_message("unexpected: %s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    elsa_context_free(&ctx);
    return m;
}

/* The refusal's status and message (into msg), and what it found. */
static int manifold_refused(int32_t V, int32_t F, const int32_t *faces, int drop, int split,
                            char *msg, size_t size, elsa_manifold_defects *found)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_manifold_options o = {drop, split};
    elsa_manifold *m = NULL;
    int rc = elsa_manifold_alloc(ctx, V, F, faces, &o, &m, NULL, found);
    assert_true(rc != ELSA_OK);
    assert_null(m);
    snprintf(msg, size, "%s", elsa_context_message(ctx));
    print_message("refused: %s\n", msg);
    elsa_context_free(&ctx);
    return rc;
}

/* Every face is its source face with the vertices mapped. */
static void check_maps(const elsa_manifold *m)
{
    for (int32_t f = 0; f < m->F; f++)
        for (int k = 0; k < 3; k++)
            assert_int_equal(m->vertex_source[m->faces[3 * f + k]],
                             m->source_faces[3 * m->face_source[f] + k]);
}

static void identity_on_a_manifold(void **state)
{
    (void)state;
    elsa_mesh *s = tu_icosphere(1);
    elsa_topology *t = NULL;
    elsa_manifold *m = manifold_ok(s->V, s->F, s->faces, 0, 0, &t);
    assert_true(elsa_manifold_is_identity(m));
    assert_int_equal(m->duplicated + m->dropped + m->removed + m->pinched + m->added, 0);
    assert_memory_equal(m->faces, s->faces, sizeof(int32_t) * 3 * (size_t)s->F);
    assert_int_equal(t->F, s->F);
    check_maps(m);
    elsa_topology_free(&t);
    elsa_manifold_free(&m);
    elsa_manifold_free(&m); /* NULL-safe */
    elsa_mesh_free(&s);
}

/* Two tetrahedra sharing one vertex (4 of the second merged into 0). */
static void pinched_vertex_split(void **state)
{
    (void)state;
    elsa_mesh *two = tu_two_tetrahedra();
    int32_t faces[24];
    for (int i = 0; i < 24; i++)
        faces[i] = two->faces[i] == 4 ? 0 : two->faces[i] > 4 ? two->faces[i] - 1 : two->faces[i];
    char msg[512];
    elsa_manifold_defects found = {-1, -1};
    assert_int_equal(manifold_refused(7, 8, faces, 0, 0, msg, sizeof msg, &found), ELSA_EINPUT);
    assert_non_null(strstr(msg, "1 pinched vertex (vertex 0: its 6 faces form 2 fans)"));
    assert_int_equal(found.duplicated, 0);
    assert_int_equal(found.pinched, 1);
    /* drop_duplicates alone does not split it */
    assert_int_equal(manifold_refused(7, 8, faces, 1, 0, msg, sizeof msg, NULL), ELSA_EINPUT);
    elsa_topology *t = NULL;
    elsa_manifold *m = manifold_ok(7, 8, faces, 0, 1, &t);
    assert_int_equal(m->V, 8);
    assert_int_equal(m->F, 8);
    assert_int_equal(m->pinched, 1);
    assert_int_equal(m->added, 1);
    assert_int_equal(m->vertex_source[7], 0);
    assert_int_equal(t->n_components, 2);
    assert_false(elsa_manifold_is_identity(m));
    check_maps(m);
    /* the fan of the lowest face keeps vertex 0: the first tetrahedron */
    for (int i = 0; i < 12; i++)
        assert_int_equal(m->faces[i], faces[i]);
    double X0[21], X[24];
    for (int i = 0; i < 21; i++)
        X0[i] = 0.5 + i;
    elsa_manifold_positions(m, X0, X);
    assert_memory_equal(X + 21, X0, 3 * sizeof(double));
    elsa_topology_free(&t);
    elsa_manifold_free(&m);
    elsa_mesh_free(&two);
}

/* A face listed twice with the same winding: the first is kept. */
static void repeated_face_dropped(void **state)
{
    (void)state;
    elsa_mesh *o = tu_octahedron();
    const int32_t extra[3] = {o->faces[10], o->faces[11], o->faces[9]}; /* face 3 rotated */
    int32_t *faces = with_faces(o, extra, 1);
    char msg[512];
    elsa_manifold_defects found;
    assert_int_equal(manifold_refused(6, 9, faces, 0, 0, msg, sizeof msg, &found), ELSA_EINPUT);
    assert_string_equal(msg, "1 duplicated face (face 8 repeats face 3)");
    assert_int_equal(found.duplicated, 1);
    elsa_manifold *m = manifold_ok(6, 9, faces, 1, 0, NULL);
    assert_int_equal(m->F, 8);
    assert_int_equal(m->dropped, 1);
    assert_int_equal(m->V, 6);
    assert_memory_equal(m->faces, o->faces, sizeof(int32_t) * 24);
    check_maps(m);
    elsa_manifold_free(&m);
    free(faces);
    elsa_mesh_free(&o);
}

/* A face listed with both windings, the wrong one first: the one wound like
 * its neighbours is kept. */
static void reversed_duplicate_keeps_the_consistent_one(void **state)
{
    (void)state;
    elsa_mesh *o = tu_octahedron();
    int32_t faces[27];
    faces[0] = o->faces[9];
    faces[1] = o->faces[11];
    faces[2] = o->faces[10];
    memcpy(faces + 3, o->faces, sizeof(int32_t) * 24);
    char msg[512];
    assert_int_equal(manifold_refused(6, 9, faces, 0, 0, msg, sizeof msg, NULL), ELSA_EINPUT);
    assert_string_equal(msg, "1 duplicated face (face 4 repeats face 0 with the opposite winding)");
    elsa_topology *t = NULL;
    elsa_manifold *m = manifold_ok(6, 9, faces, 1, 0, &t);
    assert_int_equal(m->F, 8);
    assert_int_equal(m->face_source[0], 1);
    assert_memory_equal(m->faces, o->faces, sizeof(int32_t) * 24);
    assert_int_equal(t->n_boundary_edges, 0);
    elsa_topology_free(&t);
    elsa_manifold_free(&m);
    elsa_mesh_free(&o);
}

/* A two-sided fin on a complete surface: a tetrahedron with (0 1 4) and
 * (1 0 4) on its edge (0, 1), which has two faces already: both go, and
 * vertex 4 with them. */
static void two_sided_fin_dropped_whole(void **state)
{
    (void)state;
    elsa_mesh *tet = tu_tetrahedron();
    const int32_t fin[6] = {0, 1, 4, 1, 0, 4};
    int32_t *faces = with_faces(tet, fin, 2);
    char msg[512];
    assert_int_equal(manifold_refused(5, 6, faces, 0, 0, msg, sizeof msg, NULL), ELSA_EINPUT);
    assert_string_equal(msg, "1 duplicated face (face 5 repeats face 4 with the opposite winding)");
    elsa_topology *t = NULL;
    elsa_manifold *m = manifold_ok(5, 6, faces, 1, 0, &t);
    assert_int_equal(m->V, 4);
    assert_int_equal(m->F, 4);
    assert_int_equal(m->duplicated, 1);
    assert_int_equal(m->dropped, 2);
    assert_int_equal(m->removed, 1);
    assert_int_equal(t->genus, 0);
    assert_int_equal(t->n_boundary_edges, 0);
    check_maps(m);
    elsa_topology_free(&t);
    elsa_manifold_free(&m);
    free(faces);
    elsa_mesh_free(&tet);
}

/* Duplicates and, once they are dropped, a pinched vertex: one message. */
static void both_defects_named_at_once(void **state)
{
    (void)state;
    elsa_mesh *two = tu_two_tetrahedra();
    int32_t faces[30];
    for (int i = 0; i < 24; i++)
        faces[i] = two->faces[i] == 4 ? 0 : two->faces[i] > 4 ? two->faces[i] - 1 : two->faces[i];
    memcpy(faces + 24, faces, sizeof(int32_t) * 3);      /* face 8 = face 0 */
    memcpy(faces + 27, faces + 12, sizeof(int32_t) * 3); /* face 9 = face 4 */
    char msg[512];
    elsa_manifold_defects found;
    assert_int_equal(manifold_refused(7, 10, faces, 0, 0, msg, sizeof msg, &found), ELSA_EINPUT);
    assert_string_equal(msg, "2 duplicated faces (face 8 repeats face 0, ...) and, once they are "
                             "dropped, 1 pinched vertex (vertex 0: its 6 faces form 2 fans)");
    assert_int_equal(found.duplicated, 2);
    assert_int_equal(found.pinched, 1);
    assert_int_equal(manifold_refused(7, 10, faces, 1, 0, msg, sizeof msg, NULL), ELSA_EINPUT);
    assert_string_equal(msg, "1 pinched vertex (vertex 0: its 6 faces form 2 fans)");
    assert_int_equal(manifold_refused(7, 10, faces, 0, 1, msg, sizeof msg, NULL), ELSA_EINPUT);
    assert_string_equal(msg, "2 duplicated faces (face 8 repeats face 0, ...)");
    elsa_manifold *m = manifold_ok(7, 10, faces, 1, 1, NULL);
    assert_int_equal(m->V, 8);
    assert_int_equal(m->F, 8);
    check_maps(m);
    elsa_manifold_free(&m);
    elsa_mesh_free(&two);
}

/* Merges vertex q into p (q's faces then use p; vertices after q move down
 * one); faces must have room for F triangles. */
static void merge_vertex(int32_t F, int32_t *faces, int32_t p, int32_t q)
{
    for (int32_t i = 0; i < 3 * F; i++)
        faces[i] = faces[i] == q ? (p < q ? p : p - 1) : faces[i] > q ? faces[i] - 1 : faces[i];
}

/* Two vertices of a sphere merged: a pinched vertex whose split gives the
 * sphere back (the merged vertex keeps its first fan). */
static void far_vertices_merged_and_split(void **state)
{
    (void)state;
    elsa_mesh *s = tu_icosphere(1);
    elsa_topology *t0 = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t0), ELSA_OK);
    int32_t p = 0, q = -1; /* q: shares no neighbour with p */
    for (int32_t v = 1; v < s->V && q < 0; v++) {
        int shared = elsa_topology_edge(t0, p, v) >= 0;
        for (int32_t i = t0->ring_start[v]; i < t0->ring_start[v + 1] && !shared; i++)
            shared = elsa_topology_edge(t0, p, t0->ring_vertex[i]) >= 0;
        if (!shared)
            q = v;
    }
    assert_true(q > 0);
    int32_t *faces = with_faces(s, NULL, 0);
    merge_vertex(s->F, faces, p, q);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, s->V - 1, s->F, faces, &t), ELSA_EINPUT);
    elsa_manifold *m = manifold_ok(s->V - 1, s->F, faces, 0, 1, &t);
    assert_int_equal(m->pinched, 1);
    assert_int_equal(m->V, s->V);
    assert_int_equal(t->genus, 0);
    assert_int_equal(t->n_components, 1);
    assert_int_equal(t->euler, 2);
    check_maps(m);
    elsa_topology_free(&t);
    elsa_topology_free(&t0);
    elsa_manifold_free(&m);
    free(faces);
    elsa_context_free(&ctx);
    elsa_mesh_free(&s);
}

/* Two vertices with exactly one common neighbour r merged: the edge (p, r)
 * then has four faces, two sheets crossing there; splitting its lower end
 * resolves it (one split, a manifold). */
static void crossing_sheets_split_at_the_lower_end(void **state)
{
    (void)state;
    elsa_mesh *s = tu_icosphere(1);
    elsa_context *ctx = elsa_context_alloc();
    elsa_topology *t0 = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, s->V, s->F, s->faces, &t0), ELSA_OK);
    int32_t p = -1, q = -1, r = -1;
    for (int32_t c = 0; c < s->V && p < 0; c++) {
        int32_t d = elsa_topology_degree(t0, c);
        if (d != 6)
            continue;
        int32_t a = t0->ring_vertex[t0->ring_start[c]], b = t0->ring_vertex[t0->ring_start[c] + 3];
        int common = 0;
        for (int32_t i = t0->ring_start[a]; i < t0->ring_start[a + 1]; i++)
            common += elsa_topology_edge(t0, b, t0->ring_vertex[i]) >= 0;
        if (common == 1 && elsa_topology_edge(t0, a, b) < 0) {
            p = a < b ? a : b;
            q = a < b ? b : a;
            r = c;
        }
    }
    assert_true(p >= 0);
    int32_t *faces = with_faces(s, NULL, 0);
    merge_vertex(s->F, faces, p, q);
    elsa_topology *t = NULL;
    char msg[512];
    assert_int_equal(manifold_refused(s->V - 1, s->F, faces, 0, 0, msg, sizeof msg, NULL),
                     ELSA_EINPUT);
    assert_non_null(strstr(msg, "1 pinched vertex"));
    elsa_manifold *m = manifold_ok(s->V - 1, s->F, faces, 0, 1, &t);
    assert_int_equal(m->pinched, 1);
    assert_int_equal(m->added, 1);
    int32_t rr = r > q ? r - 1 : r;
    assert_int_equal(m->vertex_source[m->V - 1], p < rr ? p : rr);
    assert_int_equal(t->n_boundary_edges, 0);
    check_maps(m);
    elsa_topology_free(&t);
    elsa_topology_free(&t0);
    elsa_manifold_free(&m);
    free(faces);
    elsa_context_free(&ctx);
    elsa_mesh_free(&s);
}

/* An edge of three faces cannot be split without leaving one alone: it
 * stays, and the topology names it. */
static void odd_edge_refused(void **state)
{
    (void)state;
    elsa_mesh *tet = tu_tetrahedron();
    const int32_t fin[3] = {0, 1, 4};
    int32_t *faces = with_faces(tet, fin, 1);
    char msg[512];
    assert_int_equal(manifold_refused(5, 5, faces, 1, 1, msg, sizeof msg, NULL), ELSA_EINPUT);
    assert_non_null(strstr(msg, "shared by more than two faces"));
    /* after a repair the message says so */
    const int32_t more[9] = {0, 1, 4, 2, 3, 5, 3, 2, 5};
    free(faces);
    faces = with_faces(tet, more, 3);
    assert_int_equal(manifold_refused(6, 7, faces, 1, 1, msg, sizeof msg, NULL), ELSA_EINPUT);
    assert_non_null(strstr(msg, "after dropping 2 faces and splitting 0 pinched vertices"));
    assert_non_null(strstr(msg, "shared by more than two faces"));
    free(faces);
    elsa_mesh_free(&tet);
}

static void bad_arguments(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    elsa_manifold *m = NULL;
    const int32_t bad[3] = {0, 1, 7}, rep[3] = {0, 1, 1};
    assert_int_equal(elsa_manifold_alloc(ctx, -1, 1, bad, NULL, &m, NULL, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_manifold_alloc(ctx, 3, 1, NULL, NULL, &m, NULL, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_manifold_alloc(ctx, 3, 0, bad, NULL, &m, NULL, NULL), ELSA_EINPUT);
    assert_int_equal(elsa_manifold_alloc(ctx, 3, 1, bad, NULL, &m, NULL, NULL), ELSA_EINPUT);
    assert_string_equal(elsa_context_message(ctx), "face 0: vertex index 7 out of range 0..2");
    assert_int_equal(elsa_manifold_alloc(ctx, 3, 1, rep, NULL, &m, NULL, NULL), ELSA_EINPUT);
    assert_string_equal(elsa_context_message(ctx), "face 0: repeats a vertex (0 1 1)");
    assert_null(m);
    elsa_context_free(&ctx);
}

/* The arrays a store keeps give the same manifold; tampered ones are named. */
static void from_arrays_checks(void **state)
{
    (void)state;
    elsa_mesh *tet = tu_tetrahedron();
    const int32_t fin[6] = {0, 1, 4, 1, 0, 4};
    int32_t *faces = with_faces(tet, fin, 2);
    elsa_manifold *m = manifold_ok(5, 6, faces, 1, 0, NULL), *b = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_manifold_from_arrays(ctx, 5, 6, faces, m->V, m->F, m->faces,
                                               m->vertex_source, m->face_source, &b),
                     ELSA_OK);
    assert_int_equal(b->duplicated, 1);
    assert_int_equal(b->dropped, 2);
    assert_int_equal(b->removed, 1);
    assert_int_equal(b->pinched, 0);
    elsa_manifold_free(&b);
    m->vertex_source[2] = 3;
    assert_int_equal(elsa_manifold_from_arrays(ctx, 5, 6, faces, m->V, m->F, m->faces,
                                               m->vertex_source, m->face_source, &b),
                     ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "is not source face"));
    m->vertex_source[2] = 9;
    assert_int_equal(elsa_manifold_from_arrays(ctx, 5, 6, faces, m->V, m->F, m->faces,
                                               m->vertex_source, m->face_source, &b),
                     ELSA_EINPUT);
    m->vertex_source[2] = 2;
    m->face_source[1] = 0;
    assert_int_equal(elsa_manifold_from_arrays(ctx, 5, 6, faces, m->V, m->F, m->faces,
                                               m->vertex_source, m->face_source, &b),
                     ELSA_EINPUT);
    assert_int_equal(elsa_manifold_from_arrays(ctx, 5, 6, NULL, m->V, m->F, m->faces,
                                               m->vertex_source, m->face_source, &b),
                     ELSA_EUSAGE);
    assert_null(b);
    elsa_manifold_free(&m);
    elsa_context_free(&ctx);
    free(faces);
    elsa_mesh_free(&tet);
}

/* Every allocation failure is reported and leaks nothing (ASan). */
static void allocation_failures(void **state)
{
    (void)state;
    elsa_mesh *two = tu_two_tetrahedra();
    int32_t faces[30];
    for (int i = 0; i < 24; i++)
        faces[i] = two->faces[i] == 4 ? 0 : two->faces[i] > 4 ? two->faces[i] - 1 : two->faces[i];
    memcpy(faces + 24, faces, sizeof(int32_t) * 3);
    memcpy(faces + 27, faces + 12, sizeof(int32_t) * 3);
    elsa_context *ctx = elsa_context_alloc();
    const elsa_manifold_options o = {1, 1};
    elsa_context_fail_allocation(ctx, 0, 0);
    elsa_manifold *m = NULL;
    elsa_topology *t = NULL;
    assert_int_equal(elsa_manifold_alloc(ctx, 7, 10, faces, &o, &m, &t, NULL), ELSA_OK);
    long n = elsa_context_fail_allocation(ctx, 0, 0);
    elsa_manifold_free(&m);
    elsa_topology_free(&t);
    for (long i = 1; i <= n; i++) {
        elsa_context_fail_allocation(ctx, i, 1);
        assert_int_equal(elsa_manifold_alloc(ctx, 7, 10, faces, &o, &m, &t, NULL), ELSA_ENOMEM);
        assert_null(m);
        assert_null(t);
    }
    elsa_context_free(&ctx);
    elsa_mesh_free(&two);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(identity_on_a_manifold),
        cmocka_unit_test(pinched_vertex_split),
        cmocka_unit_test(repeated_face_dropped),
        cmocka_unit_test(reversed_duplicate_keeps_the_consistent_one),
        cmocka_unit_test(two_sided_fin_dropped_whole),
        cmocka_unit_test(both_defects_named_at_once),
        cmocka_unit_test(far_vertices_merged_and_split),
        cmocka_unit_test(crossing_sheets_split_at_the_lower_end),
        cmocka_unit_test(odd_edge_refused),
        cmocka_unit_test(bad_arguments),
        cmocka_unit_test(from_arrays_checks),
        cmocka_unit_test(allocation_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
