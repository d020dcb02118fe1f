/* Local repair of a stalled dihedral solve (embed/repair.h): on the
 * benchmark's bent and deformed 2.5k-vertex ellipsoid, random 0.05-rad
 * errors in every bending angle leave Gauss-Newton in local minima (closure
 * 1e-12..1e-9); with repairs the closure energy falls below 1e-20 and the
 * lengths are met to 1e-9.  The repair leaves exact solves alone, keeps a
 * least-squares compromise as it was, and changes the guess only inside
 * its patch. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "embed/repair.h"
#include "synth.h"

typedef struct bend {
    elsa_synth_set *set;
    elsa_topology *t;
    double *X, *L, *beta; /* pose B: bent and deformed */
} bend;

static bend bend_alloc(void)
{
    bend b = {0};
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.vertices = 2500;
    so.steps = 2;
    so.angle = 60;
    assert_int_equal(elsa_synth_bend(NULL, &so, &b.set), ELSA_OK);
    assert_int_equal(elsa_topology_alloc(NULL, b.set->V, b.set->F, b.set->faces, &b.t), ELSA_OK);
    const int32_t V = b.t->V, E = b.t->E;
    b.X = malloc(sizeof(double) * 3 * V);
    b.L = malloc(sizeof(double) * E);
    b.beta = malloc(sizeof(double) * E);
    assert_int_equal(elsa_synth_set_positions(NULL, b.set, b.set->n - 1, b.X), ELSA_OK);
    elsa_synth_bend_deform(V, b.X);
    elsa_mesh_edge_lengths(b.t, b.X, b.L);
    elsa_mesh_bending_angles(b.t, b.X, b.beta);
    return b;
}

static void bend_free(bend *b)
{
    elsa_synth_set_free(&b->set);
    elsa_topology_free(&b->t);
    free(b->X);
    free(b->L);
    free(b->beta);
}

static double *noisy(const bend *b, uint64_t seed)
{
    double *g = malloc(sizeof(double) * b->t->E);
    for (int32_t e = 0; e < b->t->E; e++)
        g[e] = b->beta[e] + 0.05 * (2 * elsa_splitmix64_uniform(&seed) - 1);
    return g;
}

static void test_repairs_reach_closure(void **state)
{
    (void)state;
    bend b = bend_alloc();
    const int32_t V = b.t->V, E = b.t->E;
    elsa_embed_options plain = elsa_embed_options_default(), rep = plain;
    rep.repair_rounds = 6;
    double *X = malloc(sizeof(double) * 3 * V), *g = malloc(sizeof(double) * E);
    int stalled = 0;
    for (uint64_t seed = 1; seed <= 4; seed++) {
        double *g0 = noisy(&b, 100 + seed);
        elsa_embed_result r0, r;
        memcpy(g, g0, sizeof(double) * E);
        assert_int_equal(elsa_embed(NULL, b.t, b.L, g, NULL, &plain, X, &r0), ELSA_OK);
        memcpy(g, g0, sizeof(double) * E);
        assert_int_equal(elsa_embed(NULL, b.t, b.L, g, NULL, &rep, X, &r), ELSA_OK);
        double rms = 0;
        assert_int_equal(elsa_rigid_align(NULL, V, X, b.X, &rms), ELSA_OK);
        print_message("seed %d: without repairs closure %.3g, with %.3g (%d kept, %d "
                      "iterations), max_rel %.3g, aligned RMS to the original %.3g\n",
                      (int)seed, r0.closure_energy, r.closure_energy, r.repairs,
                      r.repair_iterations, r.max_rel, rms);
        assert_true(r.closure_energy_unrepaired == r0.closure_energy);
        stalled += r0.closure_energy > 1e-20;
        assert_true(r.repairs >= (r0.closure_energy > 1e-20));
        assert_true(r.closure_energy < 1e-20);
        assert_true(r.closure_energy_final < 1e-18);
        assert_true(r.max_rel < 1e-9);
        assert_true(r.converged);
        /* the lengths allow other realisations: near the original, not it */
        assert_true(rms < 1e-3);
        free(g0);
    }
    assert_true(stalled >= 2); /* the case the repair is for did occur */
    /* exact angles: nothing to repair */
    elsa_embed_result r;
    memcpy(g, b.beta, sizeof(double) * E);
    assert_int_equal(elsa_embed(NULL, b.t, b.L, g, NULL, &rep, X, &r), ELSA_OK);
    assert_int_equal(r.repairs, 0);
    assert_int_equal(r.repair_iterations, 0);
    assert_true(r.closure_energy < 1e-20);
    free(X);
    free(g);
    bend_free(&b);
}

/* Step halving (elsa_embed_dihedral_options.backtracks) on the same hard starts:
 * a rejected Levenberg-Marquardt step is halved before the damping grows.
 * With it the solves take fewer factorizations in all, halved steps are
 * counted (and none without it), each start converges to no more than a
 * decade above the plain solve's energy, the reported energy is the
 * returned angles' own, and from the true angles nothing changes. */
static void test_step_halving(void **state)
{
    (void)state;
    bend b = bend_alloc();
    const int32_t E = b.t->E;
    double *theta = malloc(sizeof(double) * 3 * b.t->F), *g = malloc(sizeof(double) * E);
    elsa_mesh_corner_angles(b.t, b.L, theta);
    elsa_embed_dihedral_options off = elsa_embed_dihedral_options_default(), on = off;
    assert_int_equal(on.backtracks, 2);
    off.backtracks = 0;
    elsa_embed_dihedral_solver *s_on = NULL, *s_off = NULL;
    assert_int_equal(elsa_embed_dihedral_solver_alloc(NULL, b.t, &on, &s_on), ELSA_OK);
    assert_int_equal(elsa_embed_dihedral_solver_alloc(NULL, b.t, &off, &s_off), ELSA_OK);
    int f_on = 0, f_off = 0, halved = 0;
    for (uint64_t seed = 1; seed <= 4; seed++) {
        double *g0 = noisy(&b, 100 + seed);
        elsa_embed_dihedral_report r_on, r_off;
        memcpy(g, g0, sizeof(double) * E);
        assert_int_equal(elsa_embed_dihedral_solve(NULL, s_off, b.L, theta, g, &r_off), ELSA_OK);
        memcpy(g, g0, sizeof(double) * E);
        assert_int_equal(elsa_embed_dihedral_solve(NULL, s_on, b.L, theta, g, &r_on), ELSA_OK);
        print_message("seed %d: factorizations %d -> %d (%d steps halved), energy %.3g -> "
                      "%.3g\n", (int)seed, r_off.factorizations, r_on.factorizations,
                      r_on.halvings, r_off.energy, r_on.energy);
        f_on += r_on.factorizations;
        f_off += r_off.factorizations;
        halved += r_on.halvings;
        assert_int_equal(r_off.halvings, 0);
        assert_true(r_on.converged);
        assert_true(r_on.energy <= 10 * r_off.energy);
        assert_true(fabs(elsa_embed_closure_energy(b.t, theta, g, NULL) - r_on.energy) <=
                    1e-6 * r_on.energy + 1e-30);
        free(g0);
    }
    assert_true(halved > 0);
    assert_true(f_on < f_off);
    memcpy(g, b.beta, sizeof(double) * E);
    elsa_embed_dihedral_report r;
    assert_int_equal(elsa_embed_dihedral_solve(NULL, s_on, b.L, theta, g, &r), ELSA_OK);
    assert_true(r.energy < 1e-24);
    assert_int_equal(r.iterations, 0);
    elsa_embed_dihedral_solver_free(&s_on);
    elsa_embed_dihedral_solver_free(&s_off);
    free(theta);
    free(g);
    bend_free(&b);
}

/* test_embed.c's ellipsoid (2 subdivisions) */
static elsa_mesh *ellipsoid(double jitter)
{
    elsa_mesh *m = tu_ellipsoid(2, 2.385, 1, 0.71);
    if (jitter > 0)
        tu_jitter(m, jitter, 17);
    return m;
}

/* The midpoint of an ellipsoid and a jittered copy is not realisable (as
 * in test_embed.c): the repairs find nothing ten times better and the
 * result is the plain solve's, bit for bit. */
static void test_compromise_unchanged(void **state)
{
    (void)state;
    elsa_mesh *a = ellipsoid(0), *c = ellipsoid(0.08);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, a->V, a->F, a->faces, &t), ELSA_OK);
    const int32_t V = t->V, E = t->E;
    double *La = malloc(sizeof(double) * E), *Lc = malloc(sizeof(double) * E);
    double *ba = malloc(sizeof(double) * E), *bc = malloc(sizeof(double) * E);
    double *L = malloc(sizeof(double) * E), *g = malloc(sizeof(double) * E);
    double *g2 = malloc(sizeof(double) * E), *g0 = malloc(sizeof(double) * E);
    double *X1 = malloc(sizeof(double) * 3 * V), *X2 = malloc(sizeof(double) * 3 * V);
    elsa_mesh_edge_lengths(t, a->X, La);
    elsa_mesh_edge_lengths(t, c->X, Lc);
    elsa_mesh_bending_angles(t, a->X, ba);
    elsa_mesh_bending_angles(t, c->X, bc);
    const double *Ls[2] = {La, Lc}, *Bs[2] = {ba, bc};
    const double w[2] = {0.5, 0.5};
    assert_int_equal(elsa_interp_combine(NULL, E, 2, Ls, Bs, w, 0, L, g, NULL), ELSA_OK);
    memcpy(g2, g, sizeof(double) * E);
    memcpy(g0, g, sizeof(double) * E);
    elsa_embed_options plain = elsa_embed_options_default(), rep = plain;
    plain.polish_mode = rep.polish_mode = ELSA_POLISH_OFF;
    rep.repair_rounds = 2;
    elsa_embed_result r1, r2;
    assert_int_equal(elsa_embed(NULL, t, L, g, a->X, &plain, X1, &r1), ELSA_OK);
    assert_int_equal(elsa_embed(NULL, t, L, g2, a->X, &rep, X2, &r2), ELSA_OK);
    print_message("midpoint: closure %.3g, repairs kept %d after %d iterations\n",
                  r1.closure_energy, r2.repairs, r2.repair_iterations);
    assert_true(r1.closure_energy > 1e-20); /* a compromise */
    assert_int_equal(r2.repairs, 0);
    assert_true(r2.repair_iterations > 0); /* tried */
    assert_memory_equal(X1, X2, sizeof(double) * 3 * V);
    assert_true(r2.closure_energy == r1.closure_energy);
    /* the second round is the same repair on a wider patch, and after two
     * in a row not kept the repairs end: one round costs less, a third none */
    elsa_embed_result r3;
    for (int rounds = 1; rounds <= 3; rounds += 2) {
        rep.repair_rounds = rounds;
        memcpy(g2, g0, sizeof(double) * E);
        assert_int_equal(elsa_embed(NULL, t, L, g2, a->X, &rep, X2, &r3), ELSA_OK);
        assert_int_equal(r3.repairs, 0);
        assert_memory_equal(X1, X2, sizeof(double) * 3 * V);
        if (rounds == 1)
            assert_true(r3.repair_iterations > 0 && r3.repair_iterations < r2.repair_iterations);
        else
            assert_int_equal(r3.repair_iterations, r2.repair_iterations);
    }
    free(La);
    free(Lc);
    free(ba);
    free(bc);
    free(L);
    free(g);
    free(g2);
    free(g0);
    free(X1);
    free(X2);
    elsa_topology_free(&t);
    elsa_mesh_free(&a);
    elsa_mesh_free(&c);
}

/* The guess changes only on edges inside the patch around the residual. */
static void test_guess_inside_patch(void **state)
{
    (void)state;
    bend b = bend_alloc();
    const int32_t V = b.t->V, E = b.t->E;
    double *g = noisy(&b, 102), *theta = malloc(sizeof(double) * 3 * b.t->F);
    double *X = malloc(sizeof(double) * 3 * V), *guess = malloc(sizeof(double) * E);
    elsa_mesh_corner_angles(b.t, b.L, theta);
    elsa_embed_dihedral_solver *ds = NULL;
    elsa_embed_reconstructor *rec = NULL;
    assert_int_equal(elsa_embed_dihedral_solver_alloc(NULL, b.t, NULL, &ds), ELSA_OK);
    assert_int_equal(elsa_embed_reconstructor_alloc(NULL, b.t, &rec), ELSA_OK);
    elsa_embed_dihedral_report dr;
    assert_int_equal(elsa_embed_dihedral_solve(NULL, ds, b.L, theta, g, &dr), ELSA_OK);
    assert_true(dr.energy > 1e-20); /* stalled: the case of a repair */
    assert_int_equal(elsa_embed_reconstruct(NULL, rec, b.L, g, X, NULL), ELSA_OK);
    int32_t patch = -1;
    elsa_embed_repair_options ro = elsa_embed_repair_options_default();
    ro.rings = 1;
    ro.hot_fraction = 1e-2;
    assert_int_equal(elsa_embed_repair_guess(NULL, b.t, theta, g, X, &ro, guess, &patch), ELSA_OK);
    double *pv = malloc(sizeof(double) * V), top = 0;
    elsa_embed_closure_energy(b.t, theta, g, pv);
    for (int32_t v = 0; v < V; v++)
        top = fmax(top, pv[v]);
    /* the patch: the hot vertices and their neighbours */
    unsigned char *in = calloc((size_t)V, 1);
    int32_t hot = 0, changed = 0, np = 0;
    for (int32_t v = 0; v < V; v++)
        hot += pv[v] > 1e-2 * top;
    for (int32_t e = 0; e < E; e++) {
        int32_t a = b.t->edges[2 * e], c = b.t->edges[2 * e + 1];
        if (pv[a] > 1e-2 * top || pv[c] > 1e-2 * top)
            in[a] = in[c] = 1;
    }
    for (int32_t v = 0; v < V; v++)
        np += in[v];
    assert_int_equal(patch, np);
    assert_true(hot > 0 && patch > hot && patch < V / 2);
    for (int32_t e = 0; e < E; e++) {
        int32_t a = b.t->edges[2 * e], c = b.t->edges[2 * e + 1];
        int inside = in[a] && in[c];
        if (isnan(g[e]))
            assert_true(isnan(guess[e]));
        else if (!inside)
            assert_true(guess[e] == g[e]);
        else
            changed += guess[e] != g[e];
    }
    assert_true(changed > 0);
    /* out of memory at each of its allocations: refused, nothing leaked */
    elsa_context *ctx = elsa_context_alloc();
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_embed_repair_guess(ctx, b.t, theta, g, X, &ro, guess, &patch), ELSA_OK);
    long n = elsa_context_fail_allocation(ctx, 0, 0);
    assert_true(n >= 1);
    for (long k = 1; k <= n; k++) {
        elsa_context_fail_allocation(ctx, k, 0);
        assert_int_equal(elsa_embed_repair_guess(ctx, b.t, theta, g, X, &ro, guess, &patch),
                         ELSA_ENOMEM);
        elsa_context_clear(ctx);
    }
    elsa_context_free(&ctx);
    /* no residual to speak of: no patch, the guess is the angles */
    memcpy(g, b.beta, sizeof(double) * E);
    assert_int_equal(elsa_embed_repair_guess(NULL, b.t, theta, g, b.X, NULL, guess, &patch),
                     ELSA_OK);
    assert_int_equal(patch, 0);
    for (int32_t e = 0; e < E; e++)
        assert_true(isnan(g[e]) ? isnan(guess[e]) : guess[e] == g[e]);
    elsa_embed_dihedral_solver_free(&ds);
    elsa_embed_reconstructor_free(&rec);
    free(in);
    free(pv);
    free(g);
    free(theta);
    free(X);
    free(guess);
    bend_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_repairs_reach_closure),
        cmocka_unit_test(test_step_halving),
        cmocka_unit_test(test_compromise_unchanged),
        cmocka_unit_test(test_guess_inside_patch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
