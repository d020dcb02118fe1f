/* Holonomy loops: the basis has Euler's count, real meshes have trivial
 * holonomy, the Jacobian is exact, and with the loops the embedder rebuilds
 * meshes with holes and handles that vertex closure alone leaves torn. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "embed/holonomy.h"

static elsa_topology *topology_of(const elsa_mesh *m)
{
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &t), ELSA_OK);
    return t;
}

static void expect_loops(elsa_mesh *m, int32_t n)
{
    elsa_topology *t = topology_of(m);
    elsa_embed_loops *lp = NULL;
    assert_int_equal(elsa_embed_loops_alloc(NULL, t, &lp), ELSA_OK);
    assert_int_equal(lp->n, n);
    for (int32_t k = 0; k < lp->n; k++) { /* each a closed walk across interior edges */
        for (int32_t i = lp->start[k]; i < lp->start[k + 1]; i++) {
            int32_t e = lp->edge[i], f = lp->face[i];
            int32_t g = lp->face[i + 1 < lp->start[k + 1] ? i + 1 : lp->start[k]];
            assert_true(elsa_topology_edge_interior(t, e));
            assert_true((t->edge_faces[2 * e] == f && t->edge_faces[2 * e + 1] == g) ||
                        (t->edge_faces[2 * e] == g && t->edge_faces[2 * e + 1] == f));
        }
    }
    elsa_embed_loops_free(&lp);
    assert_null(lp);
    elsa_embed_loops_free(&lp);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

static void test_loop_counts(void **s)
{
    (void)s;
    expect_loops(tu_icosphere(1), 0);
    expect_loops(tu_grid(6, 5), 0);
    expect_loops(tu_torus(12, 8, 2.0, 0.7), 2);
    expect_loops(tu_grid_holes(8, 6, 1), 1);
    expect_loops(tu_grid_holes(14, 6, 3), 3);
    expect_loops(tu_two_tetrahedra(), 0);
}

/* Angles of a real mesh: every loop closes, rotation and translation. */
static void expect_trivial(elsa_mesh *m)
{
    elsa_topology *t = topology_of(m);
    double *L = malloc(sizeof(double) * t->E), *b = malloc(sizeof(double) * t->E);
    elsa_mesh_edge_lengths(t, m->X, L);
    elsa_mesh_bending_angles(t, m->X, b);
    elsa_embed_loops *lp = NULL;
    assert_int_equal(elsa_embed_loops_alloc(NULL, t, &lp), ELSA_OK);
    assert_true(lp->n > 0);
    assert_true(elsa_embed_holonomy_energy(t, lp, L, b) < 1e-26);
    /* and bending one edge on a loop opens it */
    b[lp->edge[lp->start[0]]] += 0.1;
    assert_true(elsa_embed_holonomy_energy(t, lp, L, b) > 1e-4);
    elsa_embed_loops_free(&lp);
    free(L);
    free(b);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

static void test_real_angles_close(void **s)
{
    (void)s;
    elsa_mesh *m = tu_torus(16, 9, 2.0, 0.6);
    tu_jitter(m, 0.03, 3);
    expect_trivial(m);
    m = tu_grid_holes(14, 8, 3);
    tu_jitter(m, 0.01, 4);
    expect_trivial(m);
}

/* The analytic Jacobian against central differences. */
static void test_jacobian(void **s)
{
    (void)s;
    elsa_mesh *m = tu_torus(10, 7, 2.0, 0.7);
    tu_jitter(m, 0.05, 5);
    elsa_topology *t = topology_of(m);
    double *L = malloc(sizeof(double) * t->E), *b = malloc(sizeof(double) * t->E);
    elsa_mesh_edge_lengths(t, m->X, L);
    elsa_mesh_bending_angles(t, m->X, b);
    uint64_t seed = 11;
    for (int32_t e = 0; e < t->E; e++) /* away from closure: the general case */
        b[e] += 0.2 * (2 * elsa_splitmix64_uniform(&seed) - 1);
    elsa_embed_loops *lp = NULL;
    assert_int_equal(elsa_embed_loops_alloc(NULL, t, &lp), ELSA_OK);
    const double h = 0.37, d = 1e-6;
    for (int32_t k = 0; k < lp->n; k++) {
        int32_t m0 = lp->start[k], len = lp->start[k + 1] - m0;
        double r[6], *J = malloc(sizeof(double) * 6 * len);
        elsa_embed_holonomy_residual(t, lp, k, L, b, h, r, J);
        double worst = 0, scale = 0;
        for (int32_t i = 0; i < len; i++) {
            int32_t e = lp->edge[m0 + i];
            double rp[6], rm[6], b0 = b[e];
            b[e] = b0 + d;
            elsa_embed_holonomy_residual(t, lp, k, L, b, h, rp, NULL);
            b[e] = b0 - d;
            elsa_embed_holonomy_residual(t, lp, k, L, b, h, rm, NULL);
            b[e] = b0;
            for (int c = 0; c < 6; c++) {
                worst = fmax(worst, fabs((rp[c] - rm[c]) / (2 * d) - J[6 * i + c]));
                scale = fmax(scale, fabs(J[6 * i + c]));
            }
        }
        assert_true(scale > 0.1);
        assert_true(worst < 1e-7 * scale);
        free(J);
    }
    elsa_embed_loops_free(&lp);
    free(L);
    free(b);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

/* Re-embedding from perturbed angles: with the loops in the solve the mesh
 * with holes and the torus come back to their lengths. */
static void expect_embeds(elsa_mesh *m, double amp)
{
    elsa_topology *t = topology_of(m);
    double *L = malloc(sizeof(double) * t->E), *b = malloc(sizeof(double) * t->E);
    double *X = malloc(sizeof(double) * 3 * t->V);
    elsa_mesh_edge_lengths(t, m->X, L);
    elsa_mesh_bending_angles(t, m->X, b);
    uint64_t seed = 21;
    for (int32_t e = 0; e < t->E; e++)
        b[e] += amp * (2 * elsa_splitmix64_uniform(&seed) - 1);
    elsa_embed_options o = elsa_embed_options_default();
    o.polish_mode = ELSA_POLISH_OFF; /* the solve alone must do it */
    elsa_embed_result r;
    assert_int_equal(elsa_embed(NULL, t, L, b, m->X, &o, X, &r), ELSA_OK);
    if (!(r.closure_energy < 1e-20 && r.max_rel < 1e-9))
        print_message("loops %d: energy %.3g holonomy %.3g (stop %s after %d) max_rel %.3g\n",
                      r.dihedral.loops, r.closure_energy, r.dihedral.holonomy,
                      elsa_embed_stop_reason_name(r.dihedral.stop), r.dihedral.iterations,
                      r.max_rel);
    assert_true(r.dihedral.loops > 0);
    assert_true(r.closure_energy < 1e-20);
    assert_true(r.dihedral.holonomy < 1e-20);
    assert_true(r.max_rel < 1e-9);
    assert_int_equal(r.flipped, 0);
    free(L);
    free(b);
    free(X);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

static void test_embedding_with_loops(void **s)
{
    (void)s;
    elsa_mesh *m = tu_grid_holes(14, 8, 3);
    tu_jitter(m, 0.01, 6);
    expect_embeds(m, 0.05);
    m = tu_torus(16, 9, 2.0, 0.6);
    tu_jitter(m, 0.03, 7);
    expect_embeds(m, 0.05);
}

/* The ICT face (skipped without the shared data): four boundary loops. */
static void test_real_face(void **s)
{
    (void)s;
    char path[4096];
    TU_REQUIRE_DATA("ict-face/identity000.obj", path);
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = 1;
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_read(NULL, path, &ro, &m, NULL), ELSA_OK);
    elsa_topology *t = topology_of(m);
    elsa_embed_loops *lp = NULL;
    assert_int_equal(elsa_embed_loops_alloc(NULL, t, &lp), ELSA_OK);
    assert_int_equal(lp->n, t->n_boundary_loops - 1 + 2 * t->genus);
    elsa_embed_loops_free(&lp);
    elsa_topology_free(&t);
    expect_embeds(m, 1e-3);
}

/* Every allocation failure of the loop basis (and of a solver using it)
 * returns ENOMEM and leaks nothing (the sanitizer build checks). */
static void test_allocation_failures(void **s)
{
    (void)s;
    elsa_mesh *m = tu_torus(8, 6, 2.0, 0.7);
    elsa_topology *t = topology_of(m);
    elsa_context *ctx = elsa_context_alloc();
    elsa_embed_dihedral_solver *ds = NULL;
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_embed_dihedral_solver_alloc(ctx, t, NULL, &ds), ELSA_OK);
    assert_int_equal(elsa_embed_dihedral_solver_loops(ds), 2);
    elsa_embed_dihedral_solver_free(&ds);
    long n = elsa_context_fail_allocation(ctx, 0, 0);
    assert_true(n > 10);
    for (long i = 1; i <= n; i++) {
        elsa_context_fail_allocation(ctx, i, 0);
        assert_int_equal(elsa_embed_dihedral_solver_alloc(ctx, t, NULL, &ds), ELSA_ENOMEM);
        assert_null(ds);
    }
    elsa_context_fail_allocation(ctx, 0, 0);
    /* the solve needs the lengths when there are loops */
    assert_int_equal(elsa_embed_dihedral_solver_alloc(ctx, t, NULL, &ds), ELSA_OK);
    double *theta = malloc(sizeof(double) * 3 * t->F), *b = malloc(sizeof(double) * t->E);
    elsa_mesh_edge_lengths(t, m->X, b);
    elsa_mesh_corner_angles(t, b, theta);
    assert_int_equal(elsa_embed_dihedral_solve(ctx, ds, NULL, theta, b, NULL), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "loops"));
    free(theta);
    free(b);
    elsa_embed_dihedral_solver_free(&ds);
    elsa_context_free(&ctx);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_loop_counts),
        cmocka_unit_test(test_real_angles_close),
        cmocka_unit_test(test_jacobian),
        cmocka_unit_test(test_embedding_with_loops),
        cmocka_unit_test(test_real_face),
        cmocka_unit_test(test_allocation_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
