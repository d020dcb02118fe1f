/* Statistical targets: the bending range and `outside`, the elastic-shell
 * polish, the target embedding (realisable targets come back exact, others
 * as a plausible compromise), the per-face values, the usability verdict,
 * and every refusal. */
#include "testutil.h"

#include <math.h>
#include <string.h>

typedef struct fixture {
    elsa_mesh *m;
    elsa_topology *t;
    double *L, *beta;
} fixture;

static fixture fixture_of(elsa_mesh *m)
{
    fixture f = {m, NULL, NULL, NULL};
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &f.t), ELSA_OK);
    f.L = malloc(sizeof(double) * f.t->E);
    f.beta = malloc(sizeof(double) * f.t->E);
    elsa_mesh_edge_lengths(f.t, m->X, f.L);
    elsa_mesh_bending_angles(f.t, m->X, f.beta);
    return f;
}

static void fixture_free(fixture *f)
{
    elsa_topology_free(&f->t);
    elsa_mesh_free(&f->m);
    free(f->L);
    free(f->beta);
}

/* A bent ellipsoid: the shape every target here starts from. */
static fixture bent(double amount)
{
    elsa_mesh *m = tu_ellipsoid(3, 2.385, 1, 0.71);
    for (int32_t v = 0; v < m->V; v++) { /* bend about z by amount * x */
        double *p = m->X + 3 * v, a = amount * p[0], r = 1 / amount;
        double x = (r - p[1]) * sin(a), y = r - (r - p[1]) * cos(a);
        p[0] = x;
        p[1] = y;
    }
    return fixture_of(m);
}

/* Ranges on the circle: angles that straddle +-pi span a little, an input
 * is inside its own range, the margin widens it, NaN counts as outside. */
static void test_range(void **st)
{
    (void)st;
    elsa_embed_bending_range *r = NULL;
    assert_int_equal(elsa_embed_bending_range_alloc(NULL, 0, &r), ELSA_EUSAGE);
    assert_int_equal(elsa_embed_bending_range_alloc(NULL, 4, &r), ELSA_OK);
    double a[4] = {3.1, 0.2, -0.5, NAN}, b[4] = {-3.1, 0.4, -0.5, NAN};
    double empty = elsa_embed_bending_range_outside(r, a, 0.3, NULL, NULL);
    assert_double_equal(empty, 0, 0);
    elsa_embed_bending_range_add(r, a);
    elsa_embed_bending_range_add(r, b);
    assert_double_equal(r->hi[0] - r->lo[0], 2 * M_PI - 6.2, 1e-12); /* 0.083, not 6.2 */
    int32_t n = -1;
    uint8_t flags[4];
    assert_double_equal(elsa_embed_bending_range_outside(r, a, 0, &n, flags), 0, 0);
    assert_int_equal(n, 0);
    assert_double_equal(elsa_embed_bending_range_outside(r, b, 0, &n, flags), 0, 0);
    /* 0.0 on the crease edge is pi away: outside; 0.75 on edge 1 is 0.35
     * beyond 0.4, outside without margin, inside with 0.4 */
    double c[4] = {0.0, 0.75, -0.5, NAN};
    assert_double_equal(elsa_embed_bending_range_outside(r, c, 0, &n, flags), 2.0 / 3, 1e-15);
    assert_int_equal(n, 2);
    assert_int_equal(flags[0], 1);
    assert_int_equal(flags[1], 1);
    assert_int_equal(flags[2], 0);
    assert_int_equal(flags[3], 0); /* a boundary edge: never counted */
    assert_double_equal(elsa_embed_bending_range_outside(r, c, 0.4, &n, NULL), 1.0 / 3, 1e-15);
    double d[4] = {3.1, NAN, -0.5, 1.0}; /* NaN on an interior edge: outside */
    assert_double_equal(elsa_embed_bending_range_outside(r, d, 0.3, &n, NULL), 1.0 / 3, 1e-15);
    elsa_embed_bending_range_free(&r);
    elsa_embed_bending_range_free(&r);
    assert_null(r);
}

/* The shell objective is the lengths' squared relative errors plus
 * w L_e^2 / (A1 + A2) (beta_e - target_e)^2 summed over interior edges. */
static void test_shell_objective(void **st)
{
    (void)st;
    fixture f = bent(0.3);
    elsa_embed_polisher *p = NULL;
    assert_int_equal(elsa_embed_polisher_alloc(NULL, f.t, &p), ELSA_OK);
    const int32_t E = f.t->E;
    double *L = malloc(sizeof(double) * E), *target = malloc(sizeof(double) * E);
    uint64_t seed = 7;
    for (int32_t e = 0; e < E; e++) {
        L[e] = f.L[e] * (1 + 0.02 * (2 * elsa_splitmix64_uniform(&seed) - 1));
        target[e] = isnan(f.beta[e])
                        ? NAN
                        : f.beta[e] + 0.1 * (2 * elsa_splitmix64_uniform(&seed) - 1);
    }
    const double w = 2.385e-3;
    double expect = 0;
    for (int32_t e = 0; e < E; e++) {
        double r = (f.L[e] - L[e]) / L[e];
        expect += r * r;
        if (isnan(f.beta[e]))
            continue;
        double area = 0;
        for (int s = 0; s < 2; s++) {
            const int32_t *fe = f.t->face_edges + 3 * f.t->edge_faces[2 * e + s];
            area += elsa_triangle_area(L[fe[0]], L[fe[1]], L[fe[2]]);
        }
        double db = remainder(f.beta[e] - target[e], 2 * M_PI);
        expect += w * L[e] * L[e] / area * db * db;
    }
    elsa_embed_polish_options po = elsa_embed_polish_options_default();
    po.bending = w;
    assert_double_equal(elsa_embed_polish_objective(p, L, target, f.m->X, &po), expect,
                        1e-12 * expect);
    po.bending = 0; /* lengths alone */
    double lengths_only = elsa_embed_polish_objective(p, L, target, f.m->X, &po);
    assert_true(lengths_only < expect);
    /* a polish lowers it and moves the angles toward the targets */
    po.bending = w;
    po.max_iterations = 20;
    elsa_embed_polish_report rep;
    double *X = malloc(sizeof(double) * 3 * f.t->V);
    memcpy(X, f.m->X, sizeof(double) * 3 * f.t->V);
    assert_int_equal(elsa_embed_polish_shell(NULL, p, L, target, X, &po, &rep), ELSA_OK);
    assert_true(rep.objective < 0.5 * rep.objective_initial);
    assert_double_equal(elsa_embed_polish_objective(p, L, target, X, &po), rep.objective,
                        1e-9 * rep.objective);
    free(X);
    free(L);
    free(target);
    elsa_embed_polisher_free(&p);
    fixture_free(&f);
}

/* A realisable target whose own angles are among the starts comes back
 * exactly, from the realisable branch, plausible. */
static void test_target_realisable(void **st)
{
    (void)st;
    fixture a = bent(0.2), b = bent(0.45);
    const double *X[2] = {a.m->X, b.m->X};
    elsa_embed_examples *x = NULL;
    assert_int_equal(elsa_embed_examples_alloc(NULL, a.t, 2, X, 1, &x), ELSA_OK);
    assert_int_equal(x->intersections, 0);
    elsa_embed_plan *emb = NULL;
    assert_int_equal(elsa_embed_plan_alloc(NULL, a.t, NULL, &emb), ELSA_OK);
    elsa_embed_target T;
    elsa_embed_examples_target(x, b.L, NULL, a.m->X, &T);
    double *Y = malloc(sizeof(double) * 3 * a.t->V);
    elsa_embed_result r;
    assert_int_equal(elsa_embed_plan_embed_target(NULL, emb, &T, NULL, Y, &r), ELSA_OK);
    assert_int_equal(r.start, 1); /* b's own angles close at once */
    assert_true(r.start_energy < 1e-20);
    assert_int_equal(r.compromise, 0);
    assert_true(r.max_rel < 1e-9);
    assert_int_equal(r.self_intersections, 0);
    assert_double_equal(r.outside, 0, 0);
    assert_true(r.plausible);
    char why[256];
    assert_true(elsa_embed_result_usable(&r, why, sizeof why));
    assert_string_equal(why, "usable");
    free(Y);
    elsa_embed_plan_free(&emb);
    elsa_embed_examples_free(&x);
    fixture_free(&a);
    fixture_free(&b);
}

/* Lengths no mesh has (each edge off by up to 3%): the compromise keeps the
 * surface bent as its examples while the plain embedder's least-squares
 * fit crumples it. */
static void test_target_compromise(void **st)
{
    (void)st;
    fixture a = bent(0.35);
    const int32_t E = a.t->E;
    double *L = malloc(sizeof(double) * E);
    uint64_t seed = 11;
    for (int32_t e = 0; e < E; e++)
        L[e] = a.L[e] * (1 + 0.03 * (2 * elsa_splitmix64_uniform(&seed) - 1));
    assert_int_equal(elsa_mesh_lengths_check(NULL, a.t, L, NULL), ELSA_OK);
    const double *X[1] = {a.m->X};
    elsa_embed_examples *x = NULL;
    assert_int_equal(elsa_embed_examples_alloc(NULL, a.t, 1, X, 1, &x), ELSA_OK);
    elsa_embed_plan *emb = NULL;
    assert_int_equal(elsa_embed_plan_alloc(NULL, a.t, NULL, &emb), ELSA_OK);
    elsa_embed_target T;
    elsa_embed_examples_target(x, L, a.beta, a.m->X, &T);
    double *Y = malloc(sizeof(double) * 3 * a.t->V), *Z = malloc(sizeof(double) * 3 * a.t->V);
    double *b = malloc(sizeof(double) * E);
    elsa_embed_result r, plain;
    assert_int_equal(elsa_embed_plan_embed_target(NULL, emb, &T, NULL, Y, &r), ELSA_OK);
    assert_int_equal(r.compromise, 1);
    assert_true(r.converged);
    assert_true(r.plausible);
    assert_true(r.outside <= 0.02);
    assert_int_equal(r.self_intersections, 0);
    assert_true(r.max_rel < 0.1);
    /* the report is the mesh's: recomputed here */
    double rms, mx, edge;
    elsa_embed_length_errors(a.t, Y, L, &rms, &mx, &edge, NULL);
    assert_double_equal(mx, r.max_rel, 1e-15);
    elsa_mesh_bending_angles(a.t, Y, b);
    assert_double_equal(
        elsa_embed_bending_range_outside(x->range, b, ELSA_OUTSIDE_MARGIN, NULL, NULL), r.outside,
        1e-15);
    /* the plain embedder from the same angles bends more edges outside */
    memcpy(b, a.beta, sizeof(double) * E);
    assert_int_equal(elsa_embed_plan_embed(NULL, emb, L, b, a.m->X, Z, &plain), ELSA_OK);
    elsa_mesh_bending_angles(a.t, Z, b);
    double plain_outside =
        elsa_embed_bending_range_outside(x->range, b, ELSA_OUTSIDE_MARGIN, NULL, NULL);
    print_message("compromise: outside %.4f max_rel %.4f (w %g); plain: outside %.4f max_rel "
                  "%.4f\n", r.outside, r.max_rel, r.bending_weight, plain_outside,
                  plain.max_rel);
    assert_true(r.outside < plain_outside);
    free(Y);
    free(Z);
    free(b);
    free(L);
    elsa_embed_plan_free(&emb);
    elsa_embed_examples_free(&x);
    fixture_free(&a);
}

/* The verdict names the first reason a result is not usable. */
static void test_usable(void **st)
{
    (void)st;
    elsa_embed_result r;
    memset(&r, 0, sizeof r);
    r.converged = 1;
    r.max_rel = 0.01;
    r.outside = -1;
    r.self_intersections = r.example_intersections = -1;
    char why[256];
    assert_true(elsa_embed_result_usable(&r, why, sizeof why));
    r.outside = 0.031;
    r.outside_max = 0.02;
    assert_false(elsa_embed_result_usable(&r, why, sizeof why));
    assert_non_null(strstr(why, "outside 0.031 > 0.02"));
    r.outside = 0.01;
    r.self_intersections = 5;
    r.example_intersections = 4;
    assert_false(elsa_embed_result_usable(&r, why, sizeof why));
    assert_non_null(strstr(why, "5 face pairs, the examples at most 4"));
    r.example_intersections = 5; /* as many as an example: no damage */
    assert_true(elsa_embed_result_usable(&r, NULL, 0));
    r.max_rel = 0.7;
    assert_false(elsa_embed_result_usable(&r, why, sizeof why));
    assert_non_null(strstr(why, "max_rel 0.7 > 0.5"));
    r.converged = 0;
    r.dihedral.stop = ELSA_STOP_ITERATIONS;
    assert_false(elsa_embed_result_usable(&r, why, sizeof why));
    assert_non_null(strstr(why, "did not converge (stop: iterations"));
}

/* Per face: the worst relative length error of its edges, the outside
 * flag, the intersection flag (a vertex pushed through the far side). */
static void test_face_values(void **st)
{
    (void)st;
    fixture a = bent(0.3);
    const int32_t F = a.t->F;
    double *X = malloc(sizeof(double) * 3 * a.t->V), *v = malloc(sizeof(double) * 3 * F);
    memcpy(X, a.m->X, sizeof(double) * 3 * a.t->V);
    elsa_embed_bending_range *r = NULL;
    assert_int_equal(elsa_embed_bending_range_alloc(NULL, a.t->E, &r), ELSA_OK);
    elsa_embed_bending_range_add(r, a.beta);
    assert_int_equal(elsa_embed_face_values(NULL, a.t, X, a.L, r, 0.3, v), ELSA_OK);
    for (int32_t f = 0; f < F; f++) {
        assert_true(v[3 * f] < 1e-12);
        assert_double_equal(v[3 * f + 1], 0, 0);
        assert_double_equal(v[3 * f + 2], 0, 0);
    }
    /* vertex 0 pulled through the body to the opposite side */
    int32_t far = 0;
    for (int32_t u = 0; u < a.t->V; u++)
        if (X[3 * u] * X[0] + X[3 * u + 1] * X[1] + X[3 * u + 2] * X[2] <
            X[3 * far] * X[0] + X[3 * far + 1] * X[1] + X[3 * far + 2] * X[2])
            far = u;
    for (int k = 0; k < 3; k++)
        X[k] = X[3 * far + k] * 1.3;
    assert_int_equal(elsa_embed_face_values(NULL, a.t, X, a.L, r, 0.3, v), ELSA_OK);
    int crossing = 0, bad_length = 0, outside = 0;
    for (int32_t f = 0; f < F; f++) {
        crossing += v[3 * f + 2] == 1;
        bad_length += v[3 * f] > 0.5;
        outside += v[3 * f + 1] == 1;
    }
    assert_true(crossing > 0);
    assert_true(bad_length > 0);
    assert_true(outside > 0);
    elsa_embed_bending_range_free(&r);
    free(X);
    free(v);
    fixture_free(&a);
}

/* Refusals of the target embedding, and allocation failures at every step
 * leave nothing behind. */
static void test_target_errors(void **st)
{
    (void)st;
    fixture a = bent(0.3);
    elsa_context *ctx = elsa_context_alloc();
    elsa_embed_plan *emb = NULL;
    assert_int_equal(elsa_embed_plan_alloc(ctx, a.t, NULL, &emb), ELSA_OK);
    double *Y = malloc(sizeof(double) * 3 * a.t->V);
    elsa_embed_target T;
    memset(&T, 0, sizeof T);
    assert_int_equal(elsa_embed_plan_embed_target(ctx, emb, NULL, NULL, Y, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_embed_plan_embed_target(ctx, emb, &T, NULL, Y, NULL), ELSA_EUSAGE);
    elsa_embed_start bad = {NULL, NULL, "nothing", 0};
    T.L = a.L;
    T.n_starts = 1;
    T.starts = &bad;
    assert_int_equal(elsa_embed_plan_embed_target(ctx, emb, &T, NULL, Y, NULL), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "start 0 has neither angles nor positions"));
    elsa_embed_bending_range *r = NULL;
    assert_int_equal(elsa_embed_bending_range_alloc(ctx, a.t->E + 1, &r), ELSA_OK);
    T.n_starts = 0;
    T.range = r;
    assert_int_equal(elsa_embed_plan_embed_target(ctx, emb, &T, NULL, Y, NULL), ELSA_EUSAGE);
    elsa_embed_bending_range_free(&r);
    T.range = NULL;
    double *L = malloc(sizeof(double) * a.t->E);
    memcpy(L, a.L, sizeof(double) * a.t->E);
    L[3] = -1;
    T.L = L;
    assert_int_equal(elsa_embed_plan_embed_target(ctx, emb, &T, NULL, Y, NULL), ELSA_EINPUT);
    elsa_embed_examples *x = NULL;
    assert_int_equal(elsa_embed_examples_alloc(ctx, a.t, 0, NULL, 1, &x), ELSA_EUSAGE);
    /* allocation failures, every one in turn, on a compromise target */
    for (int32_t e = 0; e < a.t->E; e++)
        L[e] = a.L[e] * (1 + 0.02 * (e % 3 - 1));
    assert_int_equal(elsa_mesh_lengths_check(NULL, a.t, L, NULL), ELSA_OK);
    const double *X[1] = {a.m->X};
    long calls = 0;
    for (long n = 1;; n++) {
        elsa_embed_plan_free(&emb);
        elsa_context_fail_allocation(ctx, 0, 0);
        assert_int_equal(elsa_embed_plan_alloc(ctx, a.t, NULL, &emb), ELSA_OK);
        elsa_context_fail_allocation(ctx, n, 0);
        int rc = elsa_embed_examples_alloc(ctx, a.t, 1, X, 1, &x);
        if (!rc) {
            elsa_embed_examples_target(x, L, a.beta, a.m->X, &T);
            rc = elsa_embed_plan_embed_target(ctx, emb, &T, NULL, Y, NULL);
        }
        calls = elsa_context_fail_allocation(ctx, 0, 0);
        elsa_embed_examples_free(&x);
        if (!rc)
            break;
        assert_int_equal(rc, ELSA_ENOMEM);
        elsa_context_clear(ctx);
    }
    assert_true(calls > 0);
    free(L);
    free(Y);
    elsa_embed_plan_free(&emb);
    elsa_context_free(&ctx);
    fixture_free(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_range),           cmocka_unit_test(test_shell_objective),
        cmocka_unit_test(test_target_realisable), cmocka_unit_test(test_target_compromise),
        cmocka_unit_test(test_usable),          cmocka_unit_test(test_face_values),
        cmocka_unit_test(test_target_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
