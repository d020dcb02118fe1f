/* The embedder: re-embedding reproduces meshes, open meshes give the flex
 * nearest the guess, the reusable object, the baseline, every refusal. */
#include "testutil.h"

#include <math.h>
#include <string.h>

typedef struct fixture {
    elsa_mesh *m;
    elsa_topology *t;
    double *L, *beta, *X;
} fixture;

static fixture fixture_of(elsa_mesh *m)
{
    fixture f = {m, NULL, NULL, NULL, NULL};
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &f.t), ELSA_OK);
    f.L = malloc(sizeof(double) * f.t->E);
    f.beta = malloc(sizeof(double) * f.t->E);
    f.X = malloc(sizeof(double) * 3 * f.t->V);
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
    free(f->X);
}

static elsa_mesh *ellipsoid(int sub, double jitter)
{
    elsa_mesh *m = tu_ellipsoid(sub, 2.385, 1, 0.71);
    if (jitter > 0)
        tu_jitter(m, jitter, 17);
    return m;
}

/* Guess = true angles + uniform noise of amplitude amp on interior edges. */
static double *perturbed(const fixture *f, double amp, uint64_t seed)
{
    double *b = malloc(sizeof(double) * f->t->E);
    for (int32_t e = 0; e < f->t->E; e++)
        b[e] = f->beta[e] + amp * (2 * elsa_splitmix64_uniform(&seed) - 1);
    return b;
}

static double max_angle_diff(const fixture *f, const double *b)
{
    double d = 0;
    for (int32_t e = 0; e < f->t->E; e++)
        if (!isnan(f->beta[e]))
            d = fmax(d, fabs(remainder(b[e] - f->beta[e], 2 * M_PI)));
    return d;
}

static double diameter(const elsa_mesh *m)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int32_t i = 0; i < m->V; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], m->X[3 * i + k]);
            hi[k] = fmax(hi[k], m->X[3 * i + k]);
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* Embeds f's own lengths from guess b; checks the mesh comes back. */
static void expect_reembedding(fixture *f, double *b, double angle_tol, const char *what)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_embed_result r;
    int rc = elsa_embed(ctx, f->t, f->L, b, f->m->X, NULL, f->X, &r);
    if (rc)
        print_message("%s: %s\n", what, elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    double size = diameter(f->m);
    double dbeta = max_angle_diff(f, b);
    if (!(r.closure_energy < 1e-20 && r.max_rel < 1e-9 && r.align_rms < 1e-9 * size &&
          dbeta < angle_tol))
        print_message("%s: energy %.3g (stop %s after %d) max_rel %.3g align %.3g (size %.3g) "
                      "max angle error %.3g\n",
                      what, r.closure_energy, elsa_embed_stop_reason_name(r.dihedral.stop),
                      r.dihedral.iterations, r.max_rel, r.align_rms, size, dbeta);
    assert_true(r.converged);
    assert_int_equal(r.polish_from_reference, 0); /* solved, not copied from the reference */
    assert_int_equal(r.polished, 0);              /* exact targets need no polish */
    assert_true(r.closure_energy < 1e-20);
    assert_true(r.closure_energy_final < 1e-18);
    assert_true(r.max_rel < 1e-9);
    assert_true(r.align_rms < 1e-9 * size); /* the original, up to a rigid motion */
    assert_int_equal(r.flipped, 0);
    assert_true(dbeta < angle_tol);
    /* not the mirror image: same sign of volume, same angles */
    assert_true(elsa_mesh_volume(f->t, f->X) * elsa_mesh_volume(f->t, f->m->X) > 0);
    elsa_context_free(&ctx);
}

static void test_closed_from_own_angles(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(3, 0.01));
    double *b = perturbed(&f, 0.0, 1);
    expect_reembedding(&f, b, 1e-8, "closed, exact guess");
    free(b);
    fixture_free(&f);
}

static void test_closed_from_perturbed_angles(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(3, 0.002));
    double *b = perturbed(&f, 0.05, 2);
    expect_reembedding(&f, b, 1e-8, "closed, 0.05 rad guess");
    free(b);
    fixture_free(&f);
}

static void test_lbfgs_baseline_converges(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(2, 0.01));
    double *b = perturbed(&f, 0.01, 3);
    elsa_embed_options o = elsa_embed_options_default();
    o.dihedral.method = ELSA_DIHEDRAL_LBFGS;
    elsa_embed_result r;
    assert_int_equal(elsa_embed(NULL, f.t, f.L, b, f.m->X, &o, f.X, &r), ELSA_OK);
    assert_true(r.dihedral.energy < 1e-12);
    assert_true(r.dihedral.energy < r.dihedral.energy_initial);
    assert_int_equal(r.dihedral.factorizations, 0);
    assert_true(r.dihedral.time_to_1e6 >= 0);
    free(b);
    fixture_free(&f);
}

/* An open surface is flexible: from its own angles it comes back exactly;
 * from perturbed ones closure and lengths are met and the result is a flex
 * at least as near the guess as the original is. */
static void test_open_mesh(void **s)
{
    (void)s;
    fixture f = fixture_of(tu_grid(12, 10));
    double *b = perturbed(&f, 0.0, 4);
    expect_reembedding(&f, b, 1e-8, "open, exact guess");
    free(b);
    b = perturbed(&f, 0.05, 5);
    double *guess = malloc(sizeof(double) * f.t->E);
    memcpy(guess, b, sizeof(double) * f.t->E);
    elsa_embed_result r;
    assert_int_equal(elsa_embed(NULL, f.t, f.L, b, f.m->X, NULL, f.X, &r), ELSA_OK);
    assert_true(r.closure_energy < 1e-20);
    assert_true(r.max_rel < 1e-9);
    double to_guess = 0, true_to_guess = 0;
    for (int32_t e = 0; e < f.t->E; e++)
        if (!isnan(guess[e])) {
            to_guess += (b[e] - guess[e]) * (b[e] - guess[e]);
            true_to_guess += (f.beta[e] - guess[e]) * (f.beta[e] - guess[e]);
        }
    assert_true(sqrt(to_guess) <= sqrt(true_to_guess));
    free(guess);
    free(b);
    fixture_free(&f);
}

/* One embedder, many targets: identical to one-shot calls; reports the
 * analysis once. */
static void test_reusable_embedder(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(2, 0.02));
    elsa_mesh *g = ellipsoid(2, 0.0);
    double *L2 = malloc(sizeof(double) * f.t->E), *X2 = malloc(sizeof(double) * 3 * f.t->V);
    elsa_mesh_edge_lengths(f.t, g->X, L2);
    elsa_context *ctx = elsa_context_alloc();
    elsa_embed_plan *emb = NULL;
    assert_int_equal(elsa_embed_plan_alloc(ctx, f.t, NULL, &emb), ELSA_OK);
    const double *targets[3] = {f.L, L2, f.L};
    for (int k = 0; k < 3; k++) {
        double *b1 = perturbed(&f, 0.01, 6), *b2 = perturbed(&f, 0.01, 6);
        elsa_embed_result r1, r2;
        assert_int_equal(elsa_embed_plan_embed(ctx, emb, targets[k], b1, f.m->X, f.X, &r1),
                         ELSA_OK);
        assert_int_equal(elsa_embed(ctx, f.t, targets[k], b2, f.m->X, NULL, X2, &r2), ELSA_OK);
        assert_memory_equal(f.X, X2, sizeof(double) * 3 * f.t->V);
        assert_memory_equal(b1, b2, sizeof(double) * f.t->E);
        assert_true(r1.max_rel < 1e-9);
        assert_int_equal(r1.dihedral.iterations, r2.dihedral.iterations);
        free(b1);
        free(b2);
    }
    elsa_embed_plan_free(&emb);
    assert_null(emb);
    elsa_embed_plan_free(&emb);
    elsa_context_free(&ctx);
    free(L2);
    free(X2);
    elsa_mesh_free(&g);
    fixture_free(&f);
}

/* An unrealisable target: the midpoint (lengths and angles, weights 0.5,
 * 0.5) of f's ellipsoid and the same ellipsoid jittered by 0.08.  *Lm, *bm:
 * E each, freed by the caller. */
static void ellipsoid_midpoint(const fixture *f, double **Lm, double **bm)
{
    elsa_mesh *g = ellipsoid(2, 0.08);
    double *Lg = malloc(sizeof(double) * f->t->E), *bg = malloc(sizeof(double) * f->t->E);
    elsa_mesh_edge_lengths(f->t, g->X, Lg);
    elsa_mesh_bending_angles(f->t, g->X, bg);
    *Lm = malloc(sizeof(double) * f->t->E);
    *bm = malloc(sizeof(double) * f->t->E);
    const double *L[2] = {f->L, Lg}, *B[2] = {f->beta, bg};
    double w[2] = {0.5, 0.5};
    assert_int_equal(elsa_interp_combine(NULL, f->t->E, 2, L, B, w, 0, *Lm, *bm, NULL), ELSA_OK);
    free(Lg);
    free(bg);
    elsa_mesh_free(&g);
}

/* The midpoint of two different shapes is not exactly realisable: the
 * embedder still produces a mesh, polishes it and reports the errors. */
static void test_unrealisable_midpoint(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(2, 0.0));
    double *Lm = NULL, *bm = NULL;
    ellipsoid_midpoint(&f, &Lm, &bm);
    elsa_embed_result r;
    assert_int_equal(elsa_embed(NULL, f.t, Lm, bm, f.m->X, NULL, f.X, &r), ELSA_OK);
    double rms, mx;
    elsa_embed_length_errors(f.t, f.X, Lm, &rms, &mx, NULL, NULL);
    assert_double_equal(rms, r.rms_rel, 1e-15);
    assert_double_equal(mx, r.max_rel, 1e-15);
    assert_true(r.max_rel < 0.05);
    assert_true(r.rms_rel < 0.005);
    if (r.polished) /* the polish never makes the fit worse */
        assert_true(r.polish.objective <= r.polish.objective_initial);
    free(Lm);
    free(bm);
    fixture_free(&f);
}

/* A stall window longer than the solver's history counts as the longest it
 * keeps (63 steps): once a longer one read stale entries, or never stopped. */
static void test_stall_window_clamped(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(2, 0.0));
    double *Lm = NULL, *bm = NULL;
    ellipsoid_midpoint(&f, &Lm, &bm);
    double *theta = malloc(sizeof(double) * 3 * f.t->F), *b = malloc(sizeof(double) * f.t->E);
    elsa_mesh_corner_angles(f.t, Lm, theta);
    elsa_embed_dihedral_report rep[3];
    const int windows[3] = {63, 64, 1000};
    for (int k = 0; k < 3; k++) {
        elsa_embed_dihedral_options o = elsa_embed_dihedral_options_default();
        o.stall_window = windows[k];
        o.stall_tol = 1e-3;
        o.max_iterations = 400;
        elsa_embed_dihedral_solver *ds = NULL;
        assert_int_equal(elsa_embed_dihedral_solver_alloc(NULL, f.t, &o, &ds), ELSA_OK);
        memcpy(b, bm, sizeof(double) * f.t->E);
        assert_int_equal(elsa_embed_dihedral_solve(NULL, ds, Lm, theta, b, &rep[k]), ELSA_OK);
        elsa_embed_dihedral_solver_free(&ds);
    }
    print_message("stall window 63: %d steps, energy %.3g, stop %s\n", rep[0].iterations,
                  rep[0].energy, elsa_embed_stop_reason_name(rep[0].stop));
    assert_int_equal(rep[0].stop, ELSA_STOP_STALL); /* a compromise: the window decides */
    assert_true(rep[0].iterations > 63);
    for (int k = 1; k < 3; k++) {
        assert_int_equal(rep[k].stop, rep[0].stop);
        assert_int_equal(rep[k].iterations, rep[0].iterations);
        assert_true(rep[k].energy == rep[0].energy);
    }
    free(theta);
    free(b);
    free(Lm);
    free(bm);
    fixture_free(&f);
}

/* The polish stops once max_rel reaches max_rel_target: fewer steps than
 * without, at a fit within the target. */
static void test_polish_target(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(2, 0.0));
    elsa_mesh *g = ellipsoid(2, 0.08);
    double *Lg = malloc(sizeof(double) * f.t->E);
    elsa_mesh_edge_lengths(f.t, g->X, Lg);
    const size_t V3 = 3 * (size_t)f.t->V;
    double *X1 = malloc(sizeof(double) * V3), *X2 = malloc(sizeof(double) * V3);
    memcpy(X1, f.m->X, sizeof(double) * V3);
    memcpy(X2, f.m->X, sizeof(double) * V3);
    elsa_embed_polisher *p = NULL;
    assert_int_equal(elsa_embed_polisher_alloc(NULL, f.t, &p), ELSA_OK);
    elsa_embed_polish_options po = elsa_embed_polish_options_default();
    assert_true(po.max_rel_target == 0);
    elsa_embed_polish_report r1, r2;
    double m0, m1, m2;
    elsa_embed_length_errors(f.t, X1, Lg, NULL, &m0, NULL, NULL);
    assert_int_equal(elsa_embed_polish(NULL, p, Lg, X1, &po, &r1), ELSA_OK);
    elsa_embed_length_errors(f.t, X1, Lg, NULL, &m1, NULL, NULL);
    po.max_rel_target = sqrt(m0 * m1);
    assert_int_equal(elsa_embed_polish(NULL, p, Lg, X2, &po, &r2), ELSA_OK);
    elsa_embed_length_errors(f.t, X2, Lg, NULL, &m2, NULL, NULL);
    print_message("max_rel %.3g -> %.3g in %d steps; target %.3g: %.3g in %d steps\n", m0, m1,
                  r1.iterations, po.max_rel_target, m2, r2.iterations);
    assert_true(m1 < m0);
    assert_true(m2 <= po.max_rel_target);
    assert_true(m2 > m1);
    assert_true(r2.iterations >= 1 && r2.iterations < r1.iterations);
    elsa_embed_polisher_free(&p);
    free(X1);
    free(X2);
    free(Lg);
    elsa_mesh_free(&g);
    fixture_free(&f);
}

/* A wildly wrong initial guess folds the mesh; a second polish from the
 * reference (retry_threshold, here low to force it) finds the better fit
 * and says so.  Off, the folded result stays. */
static void test_retry_from_reference(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(2, 0.02));
    uint64_t seed = 31;
    double *Ln = malloc(sizeof(double) * f.t->E);
    for (int32_t e = 0; e < f.t->E; e++) /* not exactly realisable */
        Ln[e] = f.L[e] * (1 + 0.002 * (2 * elsa_splitmix64_uniform(&seed) - 1));
    double *b = malloc(sizeof(double) * f.t->E), *ref = malloc(sizeof(double) * 3 * f.t->V);
    for (int32_t i = 0; i < 3 * f.t->V; i++) /* a reference far off in every length */
        ref[i] = 1.2 * f.m->X[i];
    elsa_embed_options o = elsa_embed_options_default();
    elsa_embed_result r[2];
    for (int k = 0; k < 2; k++) {
        seed = 32;
        for (int32_t e = 0; e < f.t->E; e++) /* garbage angles, the same twice */
            b[e] = M_PI * (2 * elsa_splitmix64_uniform(&seed) - 1);
        o.retry_threshold = k ? 1e-4 : 0;
        assert_int_equal(elsa_embed(NULL, f.t, Ln, b, ref, &o, f.X, &r[k]), ELSA_OK);
        print_message("retry %s: max_rel %.3g rms_rel_edge %.3g from reference %d\n",
                      k ? "on" : "off", r[k].max_rel, r[k].rms_rel_edge,
                      r[k].polish_from_reference);
    }
    assert_int_equal(r[0].polish_retried, 0);
    assert_int_equal(r[0].polish_from_reference, 0);
    assert_true(r[0].max_rel > 1e-3); /* folded by the guess */
    assert_int_equal(r[1].polish_retried, 1);
    assert_int_equal(r[1].polish_from_reference, 1);
    assert_true(r[1].rms_rel_edge < 0.5 * r[0].rms_rel_edge);
    assert_true(r[1].max_rel < 1e-3);
    free(Ln);
    free(b);
    free(ref);
    fixture_free(&f);
}

static void test_refusals(void **s)
{
    (void)s;
    fixture f = fixture_of(tu_icosahedron());
    elsa_context *ctx = elsa_context_alloc();
    double *L = malloc(sizeof(double) * f.t->E);
    memcpy(L, f.L, sizeof(double) * f.t->E);
    L[3] = -1.0;
    assert_int_equal(elsa_embed(ctx, f.t, L, NULL, NULL, NULL, f.X, NULL), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "edge 3"));
    L[3] = NAN;
    assert_int_equal(elsa_embed(ctx, f.t, L, NULL, NULL, NULL, f.X, NULL), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "edge 3"));
    L[3] = 10.0; /* breaks the triangle inequality of its two faces */
    assert_int_equal(elsa_embed(ctx, f.t, L, NULL, NULL, NULL, f.X, NULL), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "triangle inequality"));
    assert_non_null(strstr(elsa_context_message(ctx), "face "));
    free(L);
    /* a single triangle has no bending angle to solve for */
    const int32_t tri[3] = {0, 1, 2};
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, 3, 1, tri, &t), ELSA_OK);
    elsa_embed_plan *emb = NULL;
    assert_int_equal(elsa_embed_plan_alloc(ctx, t, NULL, &emb), ELSA_EINPUT);
    assert_null(emb);
    assert_non_null(strstr(elsa_context_message(ctx), "no interior"));
    elsa_topology_free(&t);
    elsa_context_free(&ctx);
    fixture_free(&f);
}

/* Every allocation failure in the embedder's analysis returns ENOMEM and
 * leaks nothing (the sanitizer build checks). */
static void test_allocation_failures(void **s)
{
    (void)s;
    fixture f = fixture_of(ellipsoid(1, 0.0));
    elsa_context *ctx = elsa_context_alloc();
    elsa_embed_plan *emb = NULL;
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_embed_plan_alloc(ctx, f.t, NULL, &emb), ELSA_OK);
    elsa_embed_plan_free(&emb);
    long n = elsa_context_fail_allocation(ctx, 0, 0);
    for (long i = 1; i <= n; i++) {
        elsa_context_fail_allocation(ctx, i, 0);
        int rc = elsa_embed_plan_alloc(ctx, f.t, NULL, &emb);
        assert_int_equal(rc, ELSA_ENOMEM);
        assert_null(emb);
    }
    elsa_context_fail_allocation(ctx, 0, 0);
    elsa_context_free(&ctx);
    fixture_free(&f);
}

/* Real meshes (skipped without the shared data): their own lengths from
 * their own angles, and from a 1e-3 rad perturbation, give them back. */
static void test_real_meshes(void **s)
{
    (void)s;
    static const char *files[] = {"hand-gestures/0.off", "spot/spot.obj", "cactus/cactus0.ply"};
    char path[4096];
    TU_REQUIRE_DATA("hand-gestures/0.off", path);
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        if (!tu_data_path(files[i], path, sizeof path))
            continue;
        elsa_mesh *m = NULL;
        assert_int_equal(elsa_mesh_read(NULL, path, NULL, &m, NULL), ELSA_OK);
        fixture f = fixture_of(m);
        double *b = perturbed(&f, 0.0, 8);
        expect_reembedding(&f, b, 1e-8, files[i]);
        free(b);
        /* near-flexible real meshes: an energy of 1e-25 still leaves the
         * angles ~1e-7 uncertain (smallest singular value of J ~1e-6) */
        b = perturbed(&f, 1e-3, 9);
        expect_reembedding(&f, b, 1e-5, files[i]);
        free(b);
        fixture_free(&f);
    }
}

/* An open real mesh with slivers (the horse: edges from 2.8e-4 to 5.9e-2,
 * two boundary loops): from 1e-3 rad the closure comes back below 1e-20
 * (with a damping floor of 1e-12 of the largest diagonal entry the solves
 * crawled, the model exact and 10% gained per step, and stalled at 1e-19 to
 * 3e-18) and the lengths to 1e-7 (the reconstruction amplifies what is left
 * of the residual on the slivers); the shape is the flex nearest the guess,
 * a few 1e-7 of the size from the original. */
static void test_open_real_mesh(void **s)
{
    (void)s;
    char path[4096];
    TU_REQUIRE_DATA("horse-poses/horse-reference.obj", path);
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_read(NULL, path, NULL, &m, NULL), ELSA_OK);
    fixture f = fixture_of(m);
    for (uint64_t seed = 9; seed <= 10; seed++) {
        double *b = perturbed(&f, 1e-3, seed);
        elsa_embed_result r;
        assert_int_equal(elsa_embed(NULL, f.t, f.L, b, f.m->X, NULL, f.X, &r), ELSA_OK);
        print_message("horse, 1e-3 rad guess: closure %.3g after %d steps (stop %s), max_rel "
                      "%.3g, aligned RMS %.3g of the size\n",
                      r.closure_energy, r.dihedral.iterations,
                      elsa_embed_stop_reason_name(r.dihedral.stop), r.max_rel,
                      r.align_rms / diameter(f.m));
        assert_true(r.converged);
        assert_true(r.closure_energy < 1e-20);
        assert_true(r.max_rel < 1e-7);
        assert_true(r.align_rms < 1e-5 * diameter(f.m));
        free(b);
    }
    fixture_free(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_from_own_angles),
        cmocka_unit_test(test_closed_from_perturbed_angles),
        cmocka_unit_test(test_lbfgs_baseline_converges),
        cmocka_unit_test(test_open_mesh),
        cmocka_unit_test(test_reusable_embedder),
        cmocka_unit_test(test_unrealisable_midpoint),
        cmocka_unit_test(test_stall_window_clamped),
        cmocka_unit_test(test_polish_target),
        cmocka_unit_test(test_retry_from_reference),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_allocation_failures),
        cmocka_unit_test(test_real_meshes),
        cmocka_unit_test(test_open_real_mesh),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
