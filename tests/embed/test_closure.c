/* Closure P_v = I at the angles of real and synthetic meshes; the exact
 * Jacobian against finite differences. */
#include "testutil.h"

#include <math.h>
#include <string.h>

typedef struct angles {
    elsa_topology *t;
    double *L, *theta, *beta;
} angles;

static angles angles_of(const elsa_mesh *m)
{
    angles a = {0};
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &a.t), ELSA_OK);
    a.L = malloc(sizeof(double) * a.t->E);
    a.theta = malloc(sizeof(double) * 3 * a.t->F);
    a.beta = malloc(sizeof(double) * a.t->E);
    elsa_mesh_edge_lengths(a.t, m->X, a.L);
    elsa_mesh_corner_angles(a.t, a.L, a.theta);
    elsa_mesh_bending_angles(a.t, m->X, a.beta);
    return a;
}

static void angles_free(angles *a)
{
    elsa_topology_free(&a->t);
    free(a->L);
    free(a->theta);
    free(a->beta);
}

/* Every interior vertex closes: |P_v - I| at rounding level. */
static void expect_closure(const elsa_mesh *m, double tol)
{
    angles a = angles_of(m);
    double worst = 0;
    for (int32_t v = 0; v < a.t->V; v++) {
        double P[9];
        elsa_embed_closure_product(a.t, a.theta, a.beta, v, P);
        for (int i = 0; i < 9; i++)
            worst = fmax(worst, fabs(P[i] - (i % 4 == 0)));
    }
    double E = elsa_embed_closure_energy(a.t, a.theta, a.beta, NULL);
    if (worst > tol)
        print_message("closure worst entry %.3g energy %.3g\n", worst, E);
    assert_true(worst <= tol);
    assert_true(E <= tol * tol * a.t->V);
    angles_free(&a);
}

static void test_closure_synthetic(void **s)
{
    (void)s;
    elsa_mesh *m = tu_icosphere(3);
    for (int32_t i = 0; i < m->V; i++) { /* ellipsoid, then jitter */
        m->X[3 * i] *= 2.385;
        m->X[3 * i + 2] *= 0.71;
    }
    tu_jitter(m, 0.02, 11);
    expect_closure(m, 1e-12);
    elsa_mesh_free(&m);
    m = tu_torus(20, 12, 2.0, 0.6);
    tu_jitter(m, 0.03, 5);
    expect_closure(m, 1e-12);
    elsa_mesh_free(&m);
    m = tu_grid(9, 7);
    tu_jitter(m, 0.02, 3);
    expect_closure(m, 1e-12);
    elsa_mesh_free(&m);
}

/* Mirror images close too, and a wrong angle is detected. */
static void test_closure_mirror_and_perturbation(void **s)
{
    (void)s;
    elsa_mesh *m = tu_icosphere(2);
    tu_jitter(m, 0.03, 2);
    angles a = angles_of(m);
    for (int32_t e = 0; e < a.t->E; e++)
        a.beta[e] = -a.beta[e];
    assert_true(elsa_embed_closure_energy(a.t, a.theta, a.beta, NULL) < 1e-24);
    a.beta[17] = -a.beta[17] + 0.05;
    double per[642];
    double E = elsa_embed_closure_energy(a.t, a.theta, a.beta, per);
    assert_true(E > 1e-4);
    /* only the two endpoints of edge 17 see it */
    int32_t ea = a.t->edges[34], eb = a.t->edges[35];
    for (int32_t v = 0; v < a.t->V; v++)
        assert_true((v == ea || v == eb) ? per[v] > 1e-5 : per[v] < 1e-24);
    angles_free(&a);
    elsa_mesh_free(&m);
}

static void test_jacobian_finite_differences(void **s)
{
    (void)s;
    elsa_mesh *m = tu_icosphere(2);
    tu_jitter(m, 0.03, 9);
    angles a = angles_of(m);
    uint64_t seed = 4;
    for (int32_t e = 0; e < a.t->E; e++) /* away from closure */
        a.beta[e] += 0.2 * (2 * elsa_splitmix64_uniform(&seed) - 1);
    for (int32_t v = 0; v < a.t->V; v += 7) {
        int32_t k = elsa_topology_degree(a.t, v), s0 = a.t->ring_start[v];
        double r[3], J[3 * 16];
        double E = elsa_embed_closure_residual(a.t, a.theta, a.beta, v, r, J);
        double per[642];
        elsa_embed_closure_energy(a.t, a.theta, a.beta, per);
        assert_double_equal(E, per[v], 1e-14);
        for (int32_t i = 0; i < k; i++) {
            int32_t e = a.t->ring_edge[s0 + i];
            double h = 1e-6, b0 = a.beta[e], rp[3], rm[3];
            a.beta[e] = b0 + h;
            elsa_embed_closure_residual(a.t, a.theta, a.beta, v, rp, NULL);
            a.beta[e] = b0 - h;
            elsa_embed_closure_residual(a.t, a.theta, a.beta, v, rm, NULL);
            a.beta[e] = b0;
            for (int d = 0; d < 3; d++)
                assert_double_equal(J[3 * i + d], (rp[d] - rm[d]) / (2 * h), 1e-8);
        }
    }
    angles_free(&a);
    elsa_mesh_free(&m);
}

/* Closure at every interior vertex of the shared real meshes. */
static void test_closure_real_meshes(void **s)
{
    (void)s;
    static const char *files[] = {"spot/spot.obj", "hand-gestures/0.off",
                                  "horse-poses/horse-reference.obj", "cactus/cactus0.ply",
                                  "spacetime-faces"};
    char path[4096];
    TU_REQUIRE_DATA("spot/spot.obj", path);
    for (size_t i = 0; i < sizeof files / sizeof *files - 1; i++) {
        if (!tu_data_path(files[i], path, sizeof path))
            continue;
        elsa_context *ctx = elsa_context_alloc();
        elsa_mesh *m = NULL;
        int rc = elsa_mesh_read(ctx, path, NULL, &m, NULL);
        if (rc)
            print_message("%s\n", elsa_context_message(ctx));
        assert_int_equal(rc, ELSA_OK);
        expect_closure(m, 1e-10);
        elsa_mesh_free(&m);
        elsa_context_free(&ctx);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closure_synthetic),
        cmocka_unit_test(test_closure_mirror_and_perturbation),
        cmocka_unit_test(test_jacobian_finite_differences),
        cmocka_unit_test(test_closure_real_meshes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
