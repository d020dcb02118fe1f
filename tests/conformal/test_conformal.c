/* lib/conformal: the Lobachevsky function, the convex energy and its
 * derivatives, the flattening, the map to the sphere (inscribed meshes,
 * cross-ratios, conformal equivalence, Gauss-Bonnet), the morph through the
 * embedder, close-holes, errors and allocation failures; spot when present. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const double R_SPHERE = 2.385;

typedef struct fixture {
    elsa_mesh *m;
    elsa_topology *t;
    double *L;
} fixture;

static fixture fixture_of(elsa_mesh *m)
{
    fixture f = {m, NULL, NULL};
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &f.t), ELSA_OK);
    f.L = malloc(sizeof(double) * f.t->E);
    elsa_mesh_edge_lengths(f.t, m->X, f.L);
    return f;
}

static void fixture_free(fixture *f)
{
    elsa_mesh_free(&f->m);
    elsa_topology_free(&f->t);
    free(f->L);
}

/* An ellipsoid from a subdivided icosahedron, jittered (no symmetry). */
static elsa_mesh *ellipsoid(int sub, uint64_t seed)
{
    elsa_mesh *m = tu_ellipsoid(sub, 1.7, 1.1, 0.8);
    tu_jitter(m, 0.02, seed);
    return m;
}

/* ---- Lobachevsky -------------------------------------------------------- */

static void test_lobachevsky(void **st)
{
    (void)st;
    /* reference values from mpmath: clsin(2, 2x) / 2 at 30 digits */
    const double x[] = {0.3, 1.0, 1.2345, 2.9, 0.001, 3.14};
    const double ref[] = {0.45475039820840901211,  0.36357302543163962371,
                          0.22669065594711291251,  -0.41810059591540420878,
                          0.0072146081539777484093, -0.010749148262794792719};
    for (int i = 0; i < 6; i++) /* condition: |Lob'(x)| ulp(x) */
        assert_double_equal(elsa_lobachevsky(x[i]), ref[i],
                            4e-16 * (1 + fabs(log(2 * fabs(sin(x[i])))) * fmax(1, x[i])));
    /* Catalan's constant: Lob(pi/4) = G / 2; zeros; odd; pi-periodic */
    assert_double_equal(elsa_lobachevsky(M_PI / 4), 0.5 * 0.915965594177219015, 3e-16);
    assert_double_equal(elsa_lobachevsky(0), 0, 0);
    assert_double_equal(elsa_lobachevsky(M_PI / 2), 0, 3e-16);
    assert_double_equal(elsa_lobachevsky(M_PI), 0, 1e-15);
    assert_double_equal(elsa_lobachevsky(-0.7), -elsa_lobachevsky(0.7), 1e-16);
    assert_double_equal(elsa_lobachevsky(0.7 + M_PI), elsa_lobachevsky(0.7), 1e-15);
    assert_true(isnan(elsa_lobachevsky(NAN)));
    /* derivative -log(2 sin x) by central differences */
    for (double t = 0.2; t < 3.0; t += 0.37) {
        double h = 1e-5, d = (elsa_lobachevsky(t + h) - elsa_lobachevsky(t - h)) / (2 * h);
        assert_double_equal(d, -log(2 * sin(t)), 1e-9);
    }
}

/* ---- energy, gradient, Hessian ------------------------------------------ */

static void test_energy_derivatives(void **st)
{
    (void)st;
    elsa_mesh *g = tu_grid(6, 5);
    tu_jitter(g, 0.03, 4);
    fixture f = fixture_of(g);
    int32_t V = f.t->V;
    double *u = calloc(V, sizeof *u), *Th = malloc(sizeof(double) * V), *S = malloc(sizeof(double) * V);
    uint8_t *fixed = calloc(V, 1);
    uint64_t seed = 9;
    for (int32_t i = 0; i < V; i++) {
        u[i] = 0.3 * (elsa_splitmix64_uniform(&seed) - 0.5);
        Th[i] = 2 * M_PI - 0.1 * elsa_splitmix64_uniform(&seed);
        fixed[i] = f.t->vertex_boundary[i];
    }
    double *Lu = malloc(sizeof(double) * f.t->E);
    elsa_conformal_lengths(f.t, f.L, u, 1, Lu);
    elsa_conformal_angle_sums(f.t, Lu, S);
    double worst = 0;
    for (int32_t i = 0; i < V; i++) {
        if (fixed[i])
            continue;
        double h = 1e-6, ui = u[i];
        u[i] = ui + h;
        double Ep = elsa_conformal_energy(f.t, f.L, Th, fixed, u);
        u[i] = ui - h;
        double Em = elsa_conformal_energy(f.t, f.L, Th, fixed, u);
        u[i] = ui;
        double fd = (Ep - Em) / (2 * h), g_i = Th[i] - S[i];
        worst = fmax(worst, fabs(fd - g_i));
    }
    print_message("energy gradient vs finite differences: worst %.3g\n", worst);
    assert_true(worst < 1e-7);
    /* Hessian column j: finite differences of the angle sums against the
     * cotan Laplacian: off-diagonal -(cot a + cot b)/2 */
    int32_t j = -1;
    for (int32_t i = 0; i < V && j < 0; i++)
        if (!fixed[i])
            j = i;
    double h = 1e-6, *Sp = malloc(sizeof(double) * V), *Sm = malloc(sizeof(double) * V);
    u[j] += h;
    elsa_conformal_lengths(f.t, f.L, u, 1, Lu);
    elsa_conformal_angle_sums(f.t, Lu, Sp);
    u[j] -= 2 * h;
    elsa_conformal_lengths(f.t, f.L, u, 1, Lu);
    elsa_conformal_angle_sums(f.t, Lu, Sm);
    u[j] += h;
    elsa_conformal_lengths(f.t, f.L, u, 1, Lu);
    double *theta = malloc(sizeof(double) * 3 * f.t->F);
    elsa_mesh_corner_angles(f.t, Lu, theta);
    double *Hcol = calloc(V, sizeof *Hcol);
    for (int32_t fc = 0; fc < f.t->F; fc++)
        for (int s = 0; s < 3; s++) {
            int32_t a = f.t->faces[3 * fc + s], b = f.t->faces[3 * fc + (s + 1) % 3];
            double c = 0.5 / tan(theta[3 * fc + (s + 2) % 3]);
            if (a == j || b == j) {
                Hcol[j] += c;
                Hcol[a == j ? b : a] -= c;
            }
        }
    double hw = 0;
    for (int32_t i = 0; i < V; i++) /* dg/du = -d(sum)/du */
        hw = fmax(hw, fabs(-(Sp[i] - Sm[i]) / (2 * h) - Hcol[i]));
    print_message("cotan Hessian vs finite differences: worst %.3g\n", hw);
    assert_true(hw < 1e-7);
    free(u);
    free(Th);
    free(S);
    free(Sp);
    free(Sm);
    free(fixed);
    free(Lu);
    free(theta);
    free(Hcol);
    fixture_free(&f);
}

/* ---- flattening ------------------------------------------------------------ */

/* Flatten an open disk with its boundary fixed: angle sums 2 pi inside. */
static void test_flatten_disk(void **st)
{
    (void)st;
    elsa_mesh *g = tu_grid(14, 11);
    for (int32_t i = 0; i < g->V; i++) /* a strongly curved cap */
        g->X[3 * i + 2] += 0.6 * (g->X[3 * i] * g->X[3 * i] + g->X[3 * i + 1] * g->X[3 * i + 1]);
    tu_jitter(g, 0.01, 8);
    fixture f = fixture_of(g);
    int32_t V = f.t->V;
    double *u = calloc(V, sizeof *u), *Th = malloc(sizeof(double) * V), *S = malloc(sizeof(double) * V);
    for (int32_t i = 0; i < V; i++)
        Th[i] = 2 * M_PI;
    elsa_conformal_report r;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_conformal_factors(ctx, f.t, f.L, Th, f.t->vertex_boundary, u, NULL, &r),
                     ELSA_OK);
    print_message("flatten grid: %d steps, %d halvings, defect %.3g -> %.3g\n", r.iterations,
                  r.halvings, r.defect_initial, r.defect);
    assert_true(r.converged);
    assert_true(r.iterations <= 10);
    assert_true(r.energy <= r.energy_initial);
    assert_int_equal(r.degenerate_faces, 0);
    double *Lu = malloc(sizeof(double) * f.t->E);
    elsa_conformal_lengths(f.t, f.L, u, 1, Lu);
    elsa_conformal_angle_sums(f.t, Lu, S);
    double worst = 0;
    for (int32_t i = 0; i < V; i++)
        if (!f.t->vertex_boundary[i])
            worst = fmax(worst, fabs(S[i] - 2 * M_PI));
        else
            assert_double_equal(u[i], 0, 0);
    assert_true(worst < 1e-8);
    /* With fixed = NULL and Gauss-Bonnet-consistent targets on a closed mesh:
     * the targets of the mesh itself give u = const (0 at the pinned vertex). */
    fixture s = fixture_of(ellipsoid(2, 3));
    double *u2 = calloc(s.t->V, sizeof *u2), *T2 = malloc(sizeof(double) * s.t->V);
    elsa_conformal_angle_sums(s.t, s.L, T2);
    assert_int_equal(elsa_conformal_factors(ctx, s.t, s.L, T2, NULL, u2, NULL, &r), ELSA_OK);
    for (int32_t i = 0; i < s.t->V; i++)
        assert_double_equal(u2[i], 0, 1e-12);
    /* ... and targets not summing to pi F are refused */
    T2[0] += 0.1;
    assert_int_equal(elsa_conformal_factors(ctx, s.t, s.L, T2, NULL, u2, NULL, &r), ELSA_EINPUT);
    /* bad options and lengths */
    elsa_conformal_options o = elsa_conformal_options_default();
    o.defect_tol = 0;
    assert_int_equal(elsa_conformal_factors(ctx, f.t, f.L, Th, f.t->vertex_boundary, u, &o, &r),
                     ELSA_EUSAGE);
    o = elsa_conformal_options_default();
    o.max_iterations = 1;
    memset(u, 0, sizeof(double) * V);
    assert_int_equal(elsa_conformal_factors(ctx, f.t, f.L, Th, f.t->vertex_boundary, u, &o, &r),
                     ELSA_ENUMERIC);
    print_message("one step only: %s\n", elsa_context_message(ctx));
    f.L[3] = -1;
    assert_int_equal(elsa_conformal_factors(ctx, f.t, f.L, Th, f.t->vertex_boundary, u, NULL, &r),
                     ELSA_EINPUT);
    elsa_context_free(&ctx);
    free(u);
    free(u2);
    free(T2);
    free(Th);
    free(S);
    free(Lu);
    fixture_free(&f);
    fixture_free(&s);
}

/* ---- the sphere -------------------------------------------------------------- */

/* Checks shared by every sphere: unit radius, centroid 0, spherical area
 * 4 pi (a flip-free tiling), Gauss-Bonnet for the inscribed polyhedron,
 * conformal equivalence, cross-ratios of interior edges preserved. */
static void check_sphere(const fixture *f, const elsa_conformal_sphere *s, double tol_cr)
{
    const elsa_topology *t = f->t;
    double rmax = 0, c[3] = {0, 0, 0};
    for (int32_t i = 0; i < t->V; i++) {
        const double *x = s->X + 3 * i;
        rmax = fmax(rmax, fabs(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - 1));
        for (int k = 0; k < 3; k++)
            c[k] += x[k] / t->V;
    }
    assert_true(rmax < 1e-14);
    assert_true(s->radius_error < 1e-14);
    assert_true(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) < 1e-12);
    assert_double_equal(s->spherical_area, 4 * M_PI, 1e-9);
    assert_int_equal(s->inverted_faces, 0);
    /* chords b = exp((u_i + u_j)/2) a */
    double *b = malloc(sizeof(double) * t->E), *S = malloc(sizeof(double) * t->V);
    elsa_mesh_edge_lengths(t, s->X, b);
    double worst_eq = 0;
    for (int32_t e = 0; e < t->E; e++) {
        double pred = exp(0.5 * (s->u[t->edges[2 * e]] + s->u[t->edges[2 * e + 1]])) * f->L[e];
        worst_eq = fmax(worst_eq, fabs(b[e] / pred - 1));
    }
    /* Gauss-Bonnet: angle defects of the inscribed polyhedron sum to 4 pi;
     * a convex polyhedron has every angle sum below 2 pi */
    elsa_conformal_angle_sums(t, b, S);
    double total = 0;
    int32_t over = 0;
    for (int32_t i = 0; i < t->V; i++) {
        total += 2 * M_PI - S[i];
        over += S[i] >= 2 * M_PI;
    }
    assert_double_equal(total, 4 * M_PI, 1e-9);
    /* length cross-ratios on interior edges (all edges: closed mesh) */
    double worst_cr = 0;
    for (int32_t e = 0; e < t->E; e++) {
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        int32_t i = t->edges[2 * e], j = t->edges[2 * e + 1], k = -1, l = -1;
        for (int q = 0; q < 3; q++) {
            int32_t v1 = t->faces[3 * f1 + q], v2 = t->faces[3 * f2 + q];
            if (v1 != i && v1 != j)
                k = v1;
            if (v2 != i && v2 != j)
                l = v2;
        }
        const double *Ls[2] = {f->L, b};
        double cr[2];
        for (int w = 0; w < 2; w++) {
            const double *A = Ls[w];
            cr[w] = A[elsa_topology_edge(t, i, l)] * A[elsa_topology_edge(t, j, k)] /
                    (A[elsa_topology_edge(t, l, j)] * A[elsa_topology_edge(t, k, i)]);
        }
        worst_cr = fmax(worst_cr, fabs(cr[1] / cr[0] - 1));
    }
    print_message("sphere V %d pole %d: flatten %d steps defect %.2g; centring %d; residual "
                  "%.2g; b = e^(u_i+u_j)/2 a to %.2g; cross-ratios to %.2g; angle sums >= 2pi "
                  "at %d vertices\n", t->V, s->pole, s->flatten.iterations, s->flatten.defect,
                  s->centring_iterations, s->conformal_residual, worst_eq, worst_cr, over);
    assert_true(worst_cr < tol_cr);
    assert_true(worst_eq < tol_cr);
    assert_true(s->conformal_residual < tol_cr);
    assert_true(s->flatten.defect <= 1e-10);
    free(b);
    free(S);
}

/* An inscribed mesh of radius R: u = -log R everywhere, b = a / R, and the
 * output is the input / R up to a rotation (the centred Moebius image of a
 * centred inscribed mesh is itself). */
static void test_sphere_inscribed(void **st)
{
    (void)st;
    elsa_mesh *m = tu_icosphere(2);
    for (int32_t i = 0; i < 3 * m->V; i++)
        m->X[i] *= R_SPHERE;
    fixture f = fixture_of(m);
    elsa_conformal_sphere *s = NULL;
    assert_int_equal(elsa_conformal_sphere_alloc(NULL, f.t, f.L, m->X, NULL, &s), ELSA_OK);
    check_sphere(&f, s, 1e-10);
    for (int32_t i = 0; i < f.t->V; i++)
        assert_double_equal(s->u[i], -log(R_SPHERE), 1e-10);
    double *b = malloc(sizeof(double) * f.t->E);
    elsa_mesh_edge_lengths(f.t, s->X, b);
    for (int32_t e = 0; e < f.t->E; e++)
        assert_double_equal(b[e] / f.L[e], 1 / R_SPHERE, 1e-10);
    /* aligned to the input: X = input / R */
    for (int32_t i = 0; i < 3 * f.t->V; i++)
        assert_double_equal(s->X[i], m->X[i] / R_SPHERE, 1e-9);
    /* angle sums of a convex inscribed polyhedron stay below 2 pi */
    double *S = malloc(sizeof(double) * f.t->V);
    elsa_conformal_angle_sums(f.t, b, S);
    for (int32_t i = 0; i < f.t->V; i++)
        assert_true(S[i] < 2 * M_PI);
    /* another pole, the same sphere up to a rotation: identical chords */
    elsa_conformal_options o = elsa_conformal_options_default();
    o.pole = 17;
    elsa_conformal_sphere *s2 = NULL;
    assert_int_equal(elsa_conformal_sphere_alloc(NULL, f.t, f.L, NULL, &o, &s2), ELSA_OK);
    assert_int_equal(s2->pole, 17);
    double *b2 = malloc(sizeof(double) * f.t->E);
    elsa_mesh_edge_lengths(f.t, s2->X, b2);
    for (int32_t e = 0; e < f.t->E; e++)
        assert_double_equal(b2[e], b[e], 1e-10);
    /* the flattened layout: the pole's row is NaN */
    assert_true(isnan(s2->plane[2 * 17]));
    free(b);
    free(b2);
    free(S);
    elsa_conformal_sphere_free(&s);
    elsa_conformal_sphere_free(&s2);
    elsa_conformal_sphere_free(&s2); /* NULL-safe */
    fixture_free(&f);
}

/* Non-inscribed meshes: cross-ratios and conformal equivalence; the result
 * does not depend on the pole (Douady-Earle centring is unique). */
static void test_sphere_general(void **st)
{
    (void)st;
    fixture f = fixture_of(ellipsoid(3, 21));
    elsa_conformal_sphere *s = NULL, *s2 = NULL;
    assert_int_equal(elsa_conformal_sphere_alloc(NULL, f.t, f.L, f.m->X, NULL, &s), ELSA_OK);
    check_sphere(&f, s, 1e-10);
    /* Explicit poles: each either gives the same sphere (u to 1e-9) or says
     * plainly that no flip-free flattening exists from it (the pole lies in
     * the circumcircle of a face of the spherical mesh). */
    const int32_t poles[] = {5, 123, 400, 600, 641};
    int same = 0;
    elsa_context *ctx = elsa_context_alloc();
    for (int p = 0; p < 5; p++) {
        elsa_conformal_options o = elsa_conformal_options_default();
        o.pole = poles[p];
        int rc = elsa_conformal_sphere_alloc(ctx, f.t, f.L, f.m->X, &o, &s2);
        if (rc) {
            print_message("pole %d: %s\n", poles[p], elsa_context_message(ctx));
            assert_int_equal(rc, ELSA_ENUMERIC);
            assert_non_null(strstr(elsa_context_message(ctx), "no flip-free"));
            elsa_context_clear(ctx);
            continue;
        }
        check_sphere(&f, s2, 1e-10);
        for (int32_t i = 0; i < f.t->V; i++)
            assert_double_equal(s2->u[i], s->u[i], 1e-9);
        same++;
        elsa_conformal_sphere_free(&s2);
    }
    print_message("%d of 5 explicit poles give the same sphere\n", same);
    assert_true(same >= 2);
    elsa_context_free(&ctx);
    elsa_conformal_sphere_free(&s);
    elsa_conformal_sphere_free(&s2);
    fixture_free(&f);
    /* the smallest closed mesh: a tetrahedron (no free vertex) */
    fixture g = fixture_of(tu_tetrahedron());
    g.m->X[0] += 0.3;
    elsa_mesh_edge_lengths(g.t, g.m->X, g.L);
    assert_int_equal(elsa_conformal_sphere_alloc(NULL, g.t, g.L, g.m->X, NULL, &s), ELSA_OK);
    check_sphere(&g, s, 1e-12);
    assert_int_equal(s->flatten.free_vertices, 0);
    elsa_conformal_sphere_free(&s);
    fixture_free(&g);
}

/* ---- errors -------------------------------------------------------------------- */

static void expect_sphere_error(elsa_mesh *m, int status, const char *word)
{
    fixture f = fixture_of(m);
    elsa_context *ctx = elsa_context_alloc();
    elsa_conformal_sphere *s = NULL;
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, NULL, NULL, &s), status);
    assert_null(s);
    print_message("expected error: %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), word));
    elsa_context_free(&ctx);
    fixture_free(&f);
}

static void test_sphere_errors(void **st)
{
    (void)st;
    expect_sphere_error(tu_grid(5, 4), ELSA_EINPUT, "close-holes");
    expect_sphere_error(tu_torus(12, 8, 2.0, 0.7), ELSA_EINPUT, "genus 1");
    expect_sphere_error(tu_two_tetrahedra(), ELSA_EINPUT, "components");
    /* bad options, bad lengths */
    fixture f = fixture_of(tu_icosphere(1));
    elsa_context *ctx = elsa_context_alloc();
    elsa_conformal_sphere *s = NULL;
    elsa_conformal_options o = elsa_conformal_options_default();
    o.pole = f.t->V;
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, NULL, &o, &s), ELSA_EUSAGE);
    o.pole = -2;
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, NULL, &o, &s), ELSA_EUSAGE);
    o = elsa_conformal_options_default();
    o.centre_tol = -1;
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, NULL, &o, &s), ELSA_EUSAGE);
    o = elsa_conformal_options_default();
    o.defect_tol = NAN;
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, NULL, &o, &s), ELSA_EUSAGE);
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, NULL, NULL, NULL), ELSA_EUSAGE);
    /* a triangle inequality broken in the input */
    f.L[f.t->face_edges[0]] = 10;
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, NULL, NULL, &s), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "triangle inequality"));
    assert_null(s);
    elsa_context_free(&ctx);
    fixture_free(&f);
}

/* Every allocation failure is reported and leaks nothing (run under ASan). */
static void test_allocation_failures(void **st)
{
    (void)st;
    fixture f = fixture_of(ellipsoid(1, 5));
    elsa_context *ctx = elsa_context_alloc();
    elsa_conformal_sphere *s = NULL;
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_conformal_sphere_alloc(ctx, f.t, f.L, f.m->X, NULL, &s), ELSA_OK);
    long n = elsa_context_fail_allocation(ctx, 0, 0);
    elsa_conformal_sphere_free(&s);
    assert_true(n > 5);
    for (long i = 1; i <= n; i++) {
        elsa_context_clear(ctx);
        elsa_context_fail_allocation(ctx, i, 1);
        int rc = elsa_conformal_sphere_alloc(ctx, f.t, f.L, f.m->X, NULL, &s);
        elsa_context_fail_allocation(ctx, 0, 0);
        if (rc == ELSA_OK) { /* CHOLMOD's own allocations are not ours */
            elsa_conformal_sphere_free(&s);
            continue;
        }
        assert_int_equal(rc, ELSA_ENOMEM);
        assert_null(s);
    }
    /* close-holes and the morph as well */
    elsa_mesh *g = tu_grid(4, 3), *c = NULL;
    elsa_close_holes_options co = elsa_close_holes_options_default();
    co.rings = 2;
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_conformal_close_holes(ctx, g, &co, &c, NULL), ELSA_OK);
    n = elsa_context_fail_allocation(ctx, 0, 0);
    elsa_mesh_free(&c);
    for (long i = 1; i <= n; i++) {
        elsa_context_fail_allocation(ctx, i, 1);
        int rc = elsa_conformal_close_holes(ctx, g, &co, &c, NULL);
        elsa_context_fail_allocation(ctx, 0, 0);
        assert_int_equal(rc, ELSA_ENOMEM);
        assert_null(c);
    }
    elsa_mesh_free(&g);
    double *u = calloc(f.t->V, sizeof *u);
    elsa_conformal_morph *m = NULL;
    elsa_context_fail_allocation(ctx, 1, 1);
    assert_int_equal(elsa_conformal_morph_alloc(ctx, f.t, f.m->X, u, NULL, NULL, &m), ELSA_ENOMEM);
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_null(m);
    free(u);
    elsa_context_free(&ctx);
    fixture_free(&f);
}

/* ---- the morph -------------------------------------------------------------------- */

/* The first frame reproduces the input, the last is inscribed in the unit
 * sphere (the spherical output), both up to a rigid motion, within the
 * embedder's reported errors. */
static void run_morph(const fixture *f, const elsa_conformal_sphere *s, int steps,
                      double tol_ends)
{
    const elsa_topology *t = f->t;
    elsa_conformal_morph *m = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_conformal_morph_alloc(ctx, t, f->m->X, s->u, s->X, NULL, &m), ELSA_OK);
    double *X = malloc(sizeof(double) * 3 * t->V), *Y = malloc(sizeof(double) * 3 * t->V);
    for (int i = 0; i < steps; i++) {
        double k = (double)i / (steps - 1);
        elsa_conformal_frame fr;
        int rc = elsa_conformal_morph_frame(ctx, m, k, ELSA_CONFORMAL_REFUSE, X, &fr);
        if (rc)
            print_message("frame %d: %s\n", i, elsa_context_message(ctx));
        assert_int_equal(rc, ELSA_OK);
        print_message("frame %d k=%.3f: closure %.3g rms_rel %.3g max_rel %.3g flips %d "
                      "%.3f s\n", i, k, fr.embed.closure_energy, fr.embed.rms_rel,
                      fr.embed.max_rel, fr.embed.flipped, fr.embed.seconds_total);
        assert_int_equal(fr.embed.flipped, 0);
        if (i == 0 || i == steps - 1) {
            const double *target = i == 0 ? f->m->X : s->X;
            memcpy(Y, X, sizeof(double) * 3 * t->V);
            double rms;
            assert_int_equal(elsa_rigid_align(NULL, t->V, Y, target, &rms), ELSA_OK);
            /* the embedder's length error bounds the shape error (to a
             * factor for the mesh's rigidity) */
            double scale = i == 0 ? 0 : 1;
            for (int32_t e = 0; i == 0 && e < t->E; e++)
                scale = fmax(scale, f->L[e]);
            print_message("  end frame vs %s: rms %.3g (max_rel %.3g)\n",
                          i == 0 ? "input" : "sphere", rms, fr.embed.max_rel);
            assert_true(fr.embed.max_rel < tol_ends);
            assert_true(rms < 1e3 * fmax(fr.embed.max_rel, 1e-12) * (i == 0 ? scale : 1) + 1e-9);
            if (i == steps - 1) { /* inscribed in a unit sphere about its centroid */
                double c[3] = {0, 0, 0}, worst = 0;
                for (int32_t v = 0; v < t->V; v++)
                    for (int d = 0; d < 3; d++)
                        c[d] += X[3 * v + d] / t->V;
                for (int32_t v = 0; v < t->V; v++) {
                    double r = 0;
                    for (int d = 0; d < 3; d++)
                        r += (X[3 * v + d] - c[d]) * (X[3 * v + d] - c[d]);
                    worst = fmax(worst, fabs(sqrt(r) - 1));
                }
                print_message("  last frame radius error %.3g\n", worst);
                assert_true(worst < 1e3 * fmax(fr.embed.max_rel, 1e-12) + 1e-9);
            }
        }
    }
    /* bad arguments */
    assert_int_equal(elsa_conformal_morph_frame(ctx, m, NAN, 0, X, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_conformal_morph_frame(ctx, m, 0.5, 7, X, NULL), ELSA_EUSAGE);
    free(X);
    free(Y);
    elsa_conformal_morph_free(&m);
    elsa_conformal_morph_free(&m);
    elsa_context_free(&ctx);
}

static void test_morph(void **st)
{
    (void)st;
    fixture f = fixture_of(ellipsoid(2, 13));
    elsa_conformal_sphere *s = NULL;
    assert_int_equal(elsa_conformal_sphere_alloc(NULL, f.t, f.L, f.m->X, NULL, &s), ELSA_OK);
    run_morph(&f, s, 5, 1e-9);
    elsa_conformal_sphere_free(&s);
    fixture_free(&f);
}

/* Refuse and clamp: factors that break triangles mid-morph. */
static void test_morph_violation(void **st)
{
    (void)st;
    fixture f = fixture_of(tu_icosphere(1));
    double *u = calloc(f.t->V, sizeof *u);
    u[0] = -8; /* the edges at vertex 0 shrink by e^-4: its star's faces break */
    elsa_context *ctx = elsa_context_alloc();
    elsa_conformal_morph *m = NULL;
    assert_int_equal(elsa_conformal_morph_alloc(ctx, f.t, f.m->X, u, NULL, NULL, &m), ELSA_OK);
    double *X = malloc(sizeof(double) * 3 * f.t->V);
    elsa_conformal_frame fr;
    assert_int_equal(elsa_conformal_morph_frame(ctx, m, 1, ELSA_CONFORMAL_REFUSE, X, &fr),
                     ELSA_EINPUT);
    print_message("refused: %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), "face"));
    assert_true(fr.bad_faces > 0);
    elsa_context_clear(ctx);
    int rc = elsa_conformal_morph_frame(ctx, m, 1, ELSA_CONFORMAL_CLAMP, X, &fr);
    if (rc)
        print_message("clamp: %s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    print_message("clamped: %d bad faces, %d edges, by up to %.3g\n", fr.bad_faces,
                  fr.clamped_edges, fr.clamp_max_rel);
    assert_true(fr.clamped_edges > 0 && fr.clamp_max_rel > 0);
    free(X);
    free(u);
    elsa_conformal_morph_free(&m);
    elsa_context_free(&ctx);
    fixture_free(&f);
}

/* ---- close-holes ---------------------------------------------------------------------- */

static void test_close_holes(void **st)
{
    (void)st;
    elsa_mesh *g = tu_grid(9, 7);
    for (int rings = 0; rings <= 3; rings += 3) {
        elsa_close_holes_options o = elsa_close_holes_options_default();
        o.rings = rings;
        o.bulge = rings ? 0.5 : 0;
        elsa_mesh *c = NULL;
        elsa_close_holes_report r;
        assert_int_equal(elsa_conformal_close_holes(NULL, g, &o, &c, &r), ELSA_OK);
        assert_int_equal(r.loops, 1);
        assert_int_equal(r.longest_loop, 2 * (9 + 7));
        assert_int_equal(r.vertices_added, 1 + rings * 32);
        assert_int_equal(r.faces_added, (2 * rings + 1) * 32);
        assert_int_equal(c->V, g->V + r.vertices_added);
        assert_int_equal(memcmp(c->faces, g->faces, sizeof(int32_t) * 3 * g->F), 0);
        elsa_topology *t = NULL;
        assert_int_equal(elsa_topology_alloc(NULL, c->V, c->F, c->faces, &t), ELSA_OK);
        assert_int_equal(t->n_boundary_loops, 0);
        assert_int_equal(t->genus, 0);
        assert_int_equal(t->n_components, 1);
        /* and it maps to the sphere */
        fixture f = fixture_of(c);
        elsa_conformal_sphere *s = NULL;
        int rc = elsa_conformal_sphere_alloc(NULL, f.t, f.L, c->X, NULL, &s);
        assert_int_equal(rc, ELSA_OK);
        check_sphere(&f, s, 1e-9);
        elsa_conformal_sphere_free(&s);
        elsa_topology_free(&t);
        fixture_free(&f);
    }
    /* a closed mesh is copied; two holes give two fans */
    elsa_mesh *ico = tu_icosphere(1), *c = NULL;
    elsa_close_holes_report r;
    assert_int_equal(elsa_conformal_close_holes(NULL, ico, NULL, &c, &r), ELSA_OK);
    assert_int_equal(r.loops, 0);
    assert_int_equal(c->V, ico->V);
    elsa_mesh_free(&c);
    elsa_mesh *tor = tu_torus(10, 6, 2, 0.6);
    tor->F -= 4; /* cut away two separate pairs of faces: two holes */
    memmove(tor->faces + 6, tor->faces + 12, sizeof(int32_t) * 3 * (tor->F - 2));
    assert_int_equal(elsa_conformal_close_holes(NULL, tor, NULL, &c, &r), ELSA_OK);
    assert_int_equal(r.loops, 2);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, c->V, c->F, c->faces, &t), ELSA_OK);
    assert_int_equal(t->genus, 1);
    assert_int_equal(t->n_boundary_loops, 0);
    elsa_topology_free(&t);
    elsa_mesh_free(&c);
    /* errors */
    elsa_context *ctx = elsa_context_alloc();
    elsa_close_holes_options o = elsa_close_holes_options_default();
    o.rings = -1;
    assert_int_equal(elsa_conformal_close_holes(ctx, g, &o, &c, NULL), ELSA_EUSAGE);
    o.rings = 0;
    o.bulge = INFINITY;
    assert_int_equal(elsa_conformal_close_holes(ctx, g, &o, &c, NULL), ELSA_EUSAGE);
    o.bulge = ELSA_CLOSE_HOLES_MAX_BULGE * (1 + 1e-15);
    assert_int_equal(elsa_conformal_close_holes(ctx, g, &o, &c, NULL), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "out of range -10..10"));
    o.bulge = -1e50;
    assert_int_equal(elsa_conformal_close_holes(ctx, g, &o, &c, NULL), ELSA_EUSAGE);
    o.rings = 3;
    for (int sgn = -1; sgn <= 1; sgn += 2) { /* the bounds themselves are fine */
        o.bulge = sgn * ELSA_CLOSE_HOLES_MAX_BULGE;
        assert_int_equal(elsa_conformal_close_holes(ctx, g, &o, &c, NULL), ELSA_OK);
        assert_int_equal(elsa_mesh_check(ctx, c), ELSA_OK);
        elsa_mesh_free(&c);
    }
    /* the fill's geometry is checked: a hole whose centroid is one of its
     * vertices (zero-length edge), one whose centroid lies on the line of a
     * side (zero-area face), coordinates whose squares overflow (NaN) */
    {
        double dart[12] = {0, 0, 0, 2, 0, 0, -1, 1, 0, -1, -1, 0};
        double flat[12] = {0, 0, 0, 2, 0, 0, -1, 1, 0, -3, -1, 0};
        double huge[12] = {1e300, 0, 0, 2e300, 0, 0, -1e300, 1e300, 0, -1e300, -1e300, 0};
        const double *X[3] = {dart, flat, huge};
        const char *want[3] = {"hole 0 (at vertex 0): new face 2 has a zero-length edge "
                               "between vertices 0 and 4",
                               "hole 0 (at vertex 0): new face 2 (vertices 1, 0, 4) is "
                               "degenerate (zero area)",
                               "hole 0 (at vertex 0): new vertex 4 has a non-finite coordinate"};
        for (int i = 0; i < 3; i++) {
            elsa_mesh *q = NULL;
            assert_int_equal(elsa_mesh_alloc(ctx, 4, 2, &q), ELSA_OK);
            memcpy(q->X, X[i], sizeof dart);
            int32_t faces[6] = {0, 1, 2, 0, 2, 3};
            memcpy(q->faces, faces, sizeof faces);
            assert_int_equal(elsa_conformal_close_holes(ctx, q, NULL, &c, NULL), ELSA_EINPUT);
            assert_null(c);
            const char *msg = elsa_context_message(ctx);
            print_message("    %s\n", msg);
            if (!strstr(msg, want[i]))
                fail_msg("message \"%s\" lacks \"%s\"", msg, want[i]);
            elsa_mesh_free(&q);
        }
    }
    g->faces[0] = g->faces[1]; /* a face repeating a vertex */
    assert_int_equal(elsa_conformal_close_holes(ctx, g, NULL, &c, NULL), ELSA_EINPUT);
    assert_null(c);
    elsa_context_free(&ctx);
    elsa_mesh_free(&g);
    elsa_mesh_free(&ico);
    elsa_mesh_free(&tor);
}

/* ---- real data ---------------------------------------------------------------------------- */

static void test_spot(void **st)
{
    (void)st;
    char path[4096];
    TU_REQUIRE_DATA("spot/spot.obj", path);
    elsa_mesh *m = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_mesh_read(ctx, path, NULL, &m, NULL), ELSA_OK);
    fixture f = fixture_of(m);
    elsa_conformal_sphere *s = NULL;
    double t0 = elsa_now();
    int rc = elsa_conformal_sphere_alloc(ctx, f.t, f.L, m->X, NULL, &s);
    if (rc)
        print_message("spot: %s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    print_message("spot: sphere in %.3f s (flatten %.3f s, %d Newton steps, %d poles tried)\n",
                  elsa_now() - t0, s->seconds_flatten, s->flatten.iterations, s->poles_tried);
    check_sphere(&f, s, 1e-8);
    run_morph(&f, s, 3, 1e-8);
    elsa_conformal_sphere_free(&s);
    fixture_free(&f);
    elsa_context_free(&ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lobachevsky),
        cmocka_unit_test(test_energy_derivatives),
        cmocka_unit_test(test_flatten_disk),
        cmocka_unit_test(test_sphere_inscribed),
        cmocka_unit_test(test_sphere_general),
        cmocka_unit_test(test_sphere_errors),
        cmocka_unit_test(test_allocation_failures),
        cmocka_unit_test(test_morph),
        cmocka_unit_test(test_morph_violation),
        cmocka_unit_test(test_close_holes),
        cmocka_unit_test(test_spot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
