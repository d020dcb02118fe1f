/* Geometry against hand-computed values. */
#include "testutil.h"

#include <math.h>
#include <string.h>

static elsa_topology *topo_of(const elsa_mesh *m)
{
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &t), ELSA_OK);
    return t;
}

static void test_corner_angles_known(void **s)
{
    (void)s;
    assert_double_equal(elsa_corner_angle(1, 1, 1), M_PI / 3, 1e-15);
    assert_double_equal(elsa_corner_angle(5, 3, 4), M_PI / 2, 1e-15);
    assert_double_equal(elsa_corner_angle(3, 4, 5), atan2(3.0, 4.0), 1e-15);
    assert_double_equal(elsa_corner_angle(4, 5, 3), atan2(4.0, 3.0), 1e-15);
    /* 2.385-sided isosceles with apex side 1.17: the law of sines */
    double a = 1.17, b = 2.385;
    double apex = elsa_corner_angle(a, b, b), base = elsa_corner_angle(b, a, b);
    assert_double_equal(apex, 2 * asin(a / (2 * b)), 1e-15);
    assert_double_equal(apex + 2 * base, M_PI, 1e-14);
    /* needle: relative accuracy where acos(law of cosines) loses everything */
    double eps = 1e-9, needle = elsa_corner_angle(eps, 1, 1);
    assert_true(fabs(needle - 2 * asin(eps / 2)) <= 1e-15 * needle);
    double flat = elsa_corner_angle(2 - 1e-12, 1, 1); /* nearly pi */
    assert_true(M_PI - flat > 0 && M_PI - flat < 1e-5);
    /* degenerate and impossible triangles */
    assert_double_equal(elsa_corner_angle(2, 1, 1), M_PI, 0);
    assert_double_equal(elsa_corner_angle(3, 1, 1), M_PI, 0);
    assert_double_equal(elsa_corner_angle(1, 3, 1), 0.0, 0);
    assert_double_equal(elsa_corner_angle(1, 1, 3), 0.0, 0);
}

static void test_areas(void **s)
{
    (void)s;
    assert_double_equal(elsa_triangle_area(3, 4, 5), 6.0, 1e-14);
    assert_double_equal(elsa_triangle_area(1, 1, 1), sqrt(3.0) / 4, 1e-15);
    assert_double_equal(elsa_triangle_area(1, 1, 2), 0.0, 0);
    assert_double_equal(elsa_triangle_area(1, 1, 3), 0.0, 0);
    double A = elsa_triangle_area(1e-9, 1, 1); /* needle: base 1e-9, height ~1 */
    assert_true(fabs(A - 0.5e-9 * sqrt(1 - 0.25e-18)) < 1e-15 * A);
}

static void test_mesh_angles_sum(void **s)
{
    (void)s;
    elsa_mesh *m = tu_icosphere(2);
    tu_jitter(m, 0.01, 7);
    elsa_topology *t = topo_of(m);
    double *L = malloc(sizeof(double) * t->E), *th = malloc(sizeof(double) * 3 * t->F);
    double *A = malloc(sizeof(double) * t->F);
    elsa_mesh_edge_lengths(t, m->X, L);
    elsa_mesh_corner_angles(t, L, th);
    elsa_mesh_face_normals(t, m->X, NULL, A);
    for (int32_t f = 0; f < t->F; f++) {
        assert_double_equal(th[3 * f] + th[3 * f + 1] + th[3 * f + 2], M_PI, 1e-13);
        /* corner 0 from positions */
        const int32_t *v = t->faces + 3 * f;
        double u[3], w[3];
        for (int k = 0; k < 3; k++) {
            u[k] = m->X[3 * v[1] + k] - m->X[3 * v[0] + k];
            w[k] = m->X[3 * v[2] + k] - m->X[3 * v[0] + k];
        }
        double c = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
        double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        double sn = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        assert_double_equal(th[3 * f], atan2(sn, c), 1e-13);
        double Al = elsa_triangle_area(L[t->face_edges[3 * f]], L[t->face_edges[3 * f + 1]],
                                       L[t->face_edges[3 * f + 2]]);
        assert_double_equal(A[f], Al, 1e-14);
    }
    assert_int_equal(elsa_mesh_lengths_check(NULL, t, L, NULL), ELSA_OK);
    free(L);
    free(th);
    free(A);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

static void test_bending_tetrahedron_and_roof(void **s)
{
    (void)s;
    elsa_mesh *m = tu_tetrahedron();
    elsa_topology *t = topo_of(m);
    double beta[6];
    elsa_mesh_bending_angles(t, m->X, beta);
    /* regular tetrahedron: interior dihedral acos(1/3), bending pi - that,
     * positive on a convex closed mesh with outward normals */
    for (int e = 0; e < 6; e++)
        assert_double_equal(beta[e], M_PI - acos(1.0 / 3.0), 1e-14);
    assert_double_equal(elsa_mesh_volume(t, m->X), 8.0 / 3.0, 1e-14);
    double N[12];
    elsa_mesh_face_normals(t, m->X, N, NULL);
    for (int32_t f = 0; f < 4; f++) { /* outward: normal . centroid > 0 */
        double c = 0;
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++)
                c += N[3 * f + k] * m->X[3 * t->faces[3 * f + j] + k];
        assert_true(c > 0);
    }
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    /* roof: faces (a,b,c) and (b,a,d), wings folded down by angle phi gives
     * bending phi; folded up gives -phi; flat gives 0 */
    for (int sign = -1; sign <= 1; sign++) {
        double phi = 0.4137 * sign;
        const double X[12] = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -cos(phi), -sin(phi)};
        const int32_t T[6] = {0, 1, 2, 1, 0, 3};
        elsa_topology *r = NULL;
        assert_int_equal(elsa_topology_alloc(NULL, 4, 2, T, &r), ELSA_OK);
        double b[5];
        elsa_mesh_bending_angles(r, X, b);
        assert_double_equal(b[0], phi, 1e-15); /* edge (0, 1) */
        for (int e = 1; e < 5; e++)
            assert_true(isnan(b[e]));
        elsa_topology_free(&r);
    }
}

static void test_bending_range_near_pi(void **s)
{
    (void)s;
    /* a sharp crease, folded past vertical: |beta| close to pi, sign kept */
    for (int sign = -1; sign <= 1; sign += 2) {
        double phi = sign * (M_PI - 0.01);
        const double X[12] = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -cos(phi), -sin(phi)};
        const int32_t T[6] = {0, 1, 2, 1, 0, 3};
        elsa_topology *r = NULL;
        assert_int_equal(elsa_topology_alloc(NULL, 4, 2, T, &r), ELSA_OK);
        double b[5];
        elsa_mesh_bending_angles(r, X, b);
        assert_double_equal(b[0], phi, 1e-13);
        elsa_topology_free(&r);
    }
}

static void test_lengths_check_refusals(void **s)
{
    (void)s;
    elsa_mesh *m = tu_tetrahedron();
    elsa_topology *t = topo_of(m);
    double L[6];
    elsa_mesh_edge_lengths(t, m->X, L);
    elsa_context *ctx = elsa_context_alloc();
    int32_t nbad = -1;
    assert_int_equal(elsa_mesh_lengths_check(ctx, t, L, &nbad), ELSA_OK);
    assert_int_equal(nbad, 0);
    double bad[6];
    memcpy(bad, L, sizeof bad);
    bad[2] = 0.0;
    assert_int_equal(elsa_mesh_lengths_check(ctx, t, bad, &nbad), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "edge 2 (0, 3): length 0"));
    bad[2] = NAN;
    assert_int_equal(elsa_mesh_lengths_check(ctx, t, bad, NULL), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "edge 2"));
    memcpy(bad, L, sizeof bad);
    bad[0] = 10.0; /* edge (0, 1): faces 0 and 1 break */
    assert_int_equal(elsa_mesh_lengths_check(ctx, t, bad, &nbad), ELSA_EINPUT);
    assert_int_equal(nbad, 2);
    assert_non_null(strstr(elsa_context_message(ctx), "face 0 (0 1 2)"));
    assert_non_null(strstr(elsa_context_message(ctx), "triangle inequality"));
    elsa_context_free(&ctx);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corner_angles_known),
        cmocka_unit_test(test_areas),
        cmocka_unit_test(test_mesh_angles_sum),
        cmocka_unit_test(test_bending_tetrahedron_and_roof),
        cmocka_unit_test(test_bending_range_near_pi),
        cmocka_unit_test(test_lengths_check_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
