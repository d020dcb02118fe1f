/* Self-intersections (mesh/intersect.h) and the exact predicates under them:
 * orientations and triangle pairs against an oracle in GMP rationals, the
 * tree against brute force, touching configurations built exactly, closed
 * and interpenetrating meshes, errors, allocation failures, real meshes. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#ifdef ELSA_TEST_GMP
#include <gmp.h>
#endif

/* ---- helpers ------------------------------------------------------------ */

static elsa_topology *topo(int32_t V, int32_t F, const int32_t *faces)
{
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, V, F, faces, &t), ELSA_OK);
    return t;
}

static elsa_topology *topo_of(const elsa_mesh *m)
{
    return topo(m->V, m->F, m->faces);
}

static elsa_intersect_report count(const elsa_topology *t, const double *X, uint8_t *flags)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_intersect_report r;
    memset(&r, 0xff, sizeof r);
    int rc = elsa_mesh_self_intersections(ctx, t, X, flags, &r);
    if (rc)
        print_error("%s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    elsa_context_free(&ctx);
    return r;
}

static int64_t pairs_of(const elsa_topology *t, const double *X)
{
    return count(t, X, NULL).pairs;
}

/* The exact bounding boxes of the faces, 6 per face (malloc'd). */
static double *face_boxes(const elsa_topology *t, const double *X)
{
    double *box = malloc(sizeof(double) * 6 * (size_t)t->F);
    for (int32_t f = 0; f < t->F; f++)
        for (int k = 0; k < 3; k++) {
            const int32_t *A = t->faces + 3 * f;
            double a = X[3 * A[0] + k], b = X[3 * A[1] + k], c = X[3 * A[2] + k];
            box[6 * f + k] = fmin(a, fmin(b, c));
            box[6 * f + 3 + k] = fmax(a, fmax(b, c));
        }
    return box;
}

static int boxes_meet(const double *box, int32_t f, int32_t g)
{
    const double *p = box + 6 * f, *q = box + 6 * g;
    int overlap = 1;
    for (int k = 0; k < 3; k++)
        overlap &= p[k] <= q[3 + k] && q[k] <= p[3 + k];
    return overlap;
}

/* All pairs f < g through the one-pair test, as 2 x n ids sorted by (f, g)
 * (malloc'd; *n of them).  Pairs whose exact boxes miss each other cannot
 * meet and skip the test. */
static int32_t *brute_force(const elsa_topology *t, const double *X, int64_t *n)
{
    int64_t cap = 64;
    int32_t *p = malloc(sizeof(int32_t) * 2 * (size_t)cap);
    double *box = face_boxes(t, X);
    *n = 0;
    for (int32_t f = 0; f < t->F; f++)
        for (int32_t g = f + 1; g < t->F; g++)
            if (boxes_meet(box, f, g) && elsa_mesh_face_pair_intersect(t, X, f, g)) {
                if (*n == cap) {
                    cap *= 2;
                    p = realloc(p, sizeof(int32_t) * 2 * (size_t)cap);
                }
                p[2 * *n] = f;
                p[2 * *n + 1] = g;
                (*n)++;
            }
    free(box);
    return p;
}

/* The tree finds exactly the pairs brute force finds, flags exactly their
 * faces and the degenerate ones; returns the number of pairs. */
static int64_t check_against_brute_force(const elsa_topology *t, const double *X)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_intersector *it = NULL;
    assert_int_equal(elsa_intersector_alloc(ctx, t, &it), ELSA_OK);
    uint8_t *flags = malloc((size_t)t->F), *expect = calloc((size_t)t->F, 1);
    elsa_intersect_report r;
    assert_int_equal(elsa_intersector_self_intersections(ctx, it, X, flags, &r), ELSA_OK);
    int64_t n_tree, n_brute;
    const int32_t *tree = elsa_intersector_pairs(it, &n_tree);
    int32_t *brute = brute_force(t, X, &n_brute);
    assert_int_equal(n_tree, n_brute);
    assert_int_equal(r.pairs, n_brute);
    for (int64_t i = 0; i < n_brute; i++) {
        assert_int_equal(tree[2 * i], brute[2 * i]);
        assert_int_equal(tree[2 * i + 1], brute[2 * i + 1]);
        expect[brute[2 * i]] = expect[brute[2 * i + 1]] = ELSA_INTERSECT_PAIR;
    }
    int32_t faces = 0, degenerate = 0;
    for (int32_t f = 0; f < t->F; f++) {
        faces += expect[f] != 0;
        if (flags[f] & ELSA_INTERSECT_DEGENERATE) {
            degenerate++;
            assert_int_equal(flags[f], ELSA_INTERSECT_DEGENERATE);
            assert_int_equal(expect[f], 0);
        } else {
            assert_int_equal(flags[f], expect[f]);
        }
    }
    assert_int_equal(r.faces, faces);
    assert_int_equal(r.degenerate, degenerate);
    assert_true(r.candidates >= r.pairs);
    free(brute);
    free(flags);
    free(expect);
    elsa_intersector_free(&it);
    assert_null(it);
    elsa_context_free(&ctx);
    return n_brute;
}

/* x rounded to a multiple of 2^-e. */
static double grid(double x, int e)
{
    return ldexp(nearbyint(ldexp(x, e)), -e);
}

/* A point of the plane z = x + y with x, y multiples of 2^-50 near (x, y):
 * exactly on the plane (the sum is exact), with 50-bit coordinates that
 * make products of differences inexact in doubles. */
static void on_plane(double x, double y, double p[3])
{
    p[0] = grid(x, 50);
    p[1] = grid(y, 50);
    p[2] = p[0] + p[1];
}

/* Two separate triangles (vertices 0-2 and 3-5) as one mesh. */
static const int32_t two_faces[6] = {0, 1, 2, 3, 4, 5};

static int64_t pair_count(const double T1[9], const double T2[9])
{
    double X[18];
    memcpy(X, T1, sizeof(double) * 9);
    memcpy(X + 9, T2, sizeof(double) * 9);
    elsa_topology *t = topo(6, 2, two_faces);
    int64_t n = pairs_of(t, X);
    assert_int_equal(n, elsa_mesh_face_pair_intersect(t, X, 0, 1));
    elsa_topology_free(&t);
    return n;
}

/* orient3d in plain doubles, for the record of what it would decide. */
static double naive_orient3d(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) + u[1] * (v[2] * w[0] - v[0] * w[2]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

/* ---- the oracle: GMP rationals ------------------------------------------ */

#ifdef ELSA_TEST_GMP
typedef struct qv {
    mpq_t v[3];
} qv;

static void qv_init(qv *a, const double *p)
{
    for (int k = 0; k < 3; k++) {
        mpq_init(a->v[k]);
        if (p)
            mpq_set_d(a->v[k], p[k]);
    }
}

static void qv_clear(qv *a)
{
    for (int k = 0; k < 3; k++)
        mpq_clear(a->v[k]);
}

static void qv_sub(qv *r, const qv *a, const qv *b)
{
    for (int k = 0; k < 3; k++)
        mpq_sub(r->v[k], a->v[k], b->v[k]);
}

static void qv_cross(qv *r, const qv *a, const qv *b)
{
    mpq_t x, y;
    mpq_init(x);
    mpq_init(y);
    for (int k = 0; k < 3; k++) {
        int i = (k + 1) % 3, j = (k + 2) % 3;
        mpq_mul(x, a->v[i], b->v[j]);
        mpq_mul(y, a->v[j], b->v[i]);
        mpq_sub(r->v[k], x, y);
    }
    mpq_clear(x);
    mpq_clear(y);
}

static void qv_dot(mpq_t r, const qv *a, const qv *b)
{
    mpq_t x;
    mpq_init(x);
    mpq_set_ui(r, 0, 1);
    for (int k = 0; k < 3; k++) {
        mpq_mul(x, a->v[k], b->v[k]);
        mpq_add(r, r, x);
    }
    mpq_clear(x);
}

static int q_orient3d(const double *a, const double *b, const double *c, const double *d)
{
    qv A, B, C, D, u, w, n;
    qv_init(&A, a);
    qv_init(&B, b);
    qv_init(&C, c);
    qv_init(&D, d);
    qv_init(&u, NULL);
    qv_init(&w, NULL);
    qv_init(&n, NULL);
    qv_sub(&u, &B, &A);
    qv_sub(&w, &C, &A);
    qv_cross(&n, &u, &w);
    qv_sub(&u, &D, &A);
    mpq_t s;
    mpq_init(s);
    qv_dot(s, &n, &u);
    int sign = mpq_sgn(s);
    mpq_clear(s);
    qv_clear(&A);
    qv_clear(&B);
    qv_clear(&C);
    qv_clear(&D);
    qv_clear(&u);
    qv_clear(&w);
    qv_clear(&n);
    return sign;
}

static int q_orient2d(const double *a, const double *b, const double *c)
{
    double A[3] = {a[0], a[1], 0}, B[3] = {b[0], b[1], 0}, C[3] = {c[0], c[1], 0};
    double D[3] = {a[0], a[1], 1};
    /* (b - a) x (c - a) . e_z: the side of a + e_z against the plane (a, b, c) */
    return q_orient3d(A, B, C, D);
}

static int q_degenerate(const double *a, const double *b, const double *c)
{
    qv A, B, C, u, w, n;
    qv_init(&A, a);
    qv_init(&B, b);
    qv_init(&C, c);
    qv_init(&u, NULL);
    qv_init(&w, NULL);
    qv_init(&n, NULL);
    qv_sub(&u, &B, &A);
    qv_sub(&w, &C, &A);
    qv_cross(&n, &u, &w);
    int zero = !mpq_sgn(n.v[0]) && !mpq_sgn(n.v[1]) && !mpq_sgn(n.v[2]);
    qv_clear(&A);
    qv_clear(&B);
    qv_clear(&C);
    qv_clear(&u);
    qv_clear(&w);
    qv_clear(&n);
    return zero;
}

/* Narrows [lo, hi] to the t with g0 + t (g1 - g0) >= 0; 0 when empty. */
static int q_halfline(mpq_t lo, mpq_t hi, const mpq_t g0, const mpq_t g1)
{
    int c = mpq_cmp(g1, g0);
    if (c == 0)
        return mpq_sgn(g0) >= 0;
    mpq_t t, d;
    mpq_init(t);
    mpq_init(d);
    mpq_sub(d, g0, g1);
    mpq_div(t, g0, d); /* the root g0 / (g0 - g1) */
    if (c > 0 && mpq_cmp(t, lo) > 0)
        mpq_set(lo, t); /* increasing: t >= root */
    if (c < 0 && mpq_cmp(t, hi) < 0)
        mpq_set(hi, t);
    mpq_clear(t);
    mpq_clear(d);
    return mpq_cmp(lo, hi) <= 0;
}

/* The t in [0, 1] with p + t (q - p) in the closed triangle (a, b, c)
 * (non-degenerate): 1 and their range [lo, hi], or 0.  The plane pins t
 * (or holds the whole segment), then each side's half-plane
 * ((w - u) x (x - u)) . n >= 0 cuts the range: linear in t. */
static int q_clip(const double *p, const double *q, const double *a, const double *b,
                  const double *c, mpq_t lo, mpq_t hi)
{
    qv P, Q, T[3], u, w, n, x;
    qv_init(&P, p);
    qv_init(&Q, q);
    qv_init(&T[0], a);
    qv_init(&T[1], b);
    qv_init(&T[2], c);
    qv_init(&u, NULL);
    qv_init(&w, NULL);
    qv_init(&n, NULL);
    qv_init(&x, NULL);
    qv_sub(&u, &T[1], &T[0]);
    qv_sub(&w, &T[2], &T[0]);
    qv_cross(&n, &u, &w);
    mpq_t g0, g1;
    mpq_init(g0);
    mpq_init(g1);
    mpq_set_ui(lo, 0, 1);
    mpq_set_ui(hi, 1, 1);
    qv_sub(&u, &P, &T[0]);
    qv_dot(g0, &n, &u);
    qv_sub(&u, &Q, &T[0]);
    qv_dot(g1, &n, &u);
    int ok = 1;
    if (mpq_cmp(g0, g1) == 0) {
        ok = mpq_sgn(g0) == 0;
    } else { /* both half-lines: the root itself */
        mpq_t g0n, g1n;
        mpq_init(g0n);
        mpq_init(g1n);
        mpq_neg(g0n, g0);
        mpq_neg(g1n, g1);
        ok = q_halfline(lo, hi, g0, g1) && q_halfline(lo, hi, g0n, g1n);
        mpq_clear(g0n);
        mpq_clear(g1n);
    }
    for (int e = 0; e < 3 && ok; e++) {
        const qv *s = &T[e], *f = &T[(e + 1) % 3];
        qv_sub(&w, f, s);
        qv_sub(&u, &P, s);
        qv_cross(&x, &w, &u);
        qv_dot(g0, &x, &n);
        qv_sub(&u, &Q, s);
        qv_cross(&x, &w, &u);
        qv_dot(g1, &x, &n);
        ok = q_halfline(lo, hi, g0, g1);
    }
    mpq_clear(g0);
    mpq_clear(g1);
    qv_clear(&P);
    qv_clear(&Q);
    for (int k = 0; k < 3; k++)
        qv_clear(&T[k]);
    qv_clear(&u);
    qv_clear(&w);
    qv_clear(&n);
    qv_clear(&x);
    return ok;
}

/* The rule of intersect.h by another road: faces f and g (non-degenerate)
 * intersect when some side of one meets the other at a point that their
 * shared corners do not explain (the extreme points of the intersection
 * lie on sides; a point of a side other than a shared end is unexplained,
 * a shared side explains itself). */
static int q_pair(const elsa_topology *t, const double *X, int32_t f, int32_t g)
{
    const int32_t *F2[2] = {t->faces + 3 * f, t->faces + 3 * g};
    int hit = 0;
    mpq_t lo, hi;
    mpq_init(lo);
    mpq_init(hi);
    for (int side = 0; side < 2 && !hit; side++) {
        const int32_t *A = F2[side], *B = F2[1 - side];
        for (int e = 0; e < 3 && !hit; e++) {
            int32_t p = A[e], q = A[(e + 1) % 3];
            int sp = p == B[0] || p == B[1] || p == B[2], sq = q == B[0] || q == B[1] || q == B[2];
            if (sp && sq)
                continue;
            if (!q_clip(X + 3 * p, X + 3 * q, X + 3 * B[0], X + 3 * B[1], X + 3 * B[2], lo, hi))
                continue;
            if (sp)
                hit = mpq_sgn(hi) > 0;
            else if (sq)
                hit = mpq_cmp_ui(lo, 1, 1) < 0;
            else
                hit = 1;
        }
    }
    mpq_clear(lo);
    mpq_clear(hi);
    return hit;
}

static int q_face_degenerate(const elsa_topology *t, const double *X, int32_t f)
{
    const int32_t *A = t->faces + 3 * f;
    return q_degenerate(X + 3 * A[0], X + 3 * A[1], X + 3 * A[2]);
}

/* elsa_mesh_face_pair_intersect against the oracle for faces f, g. */
static void check_pair(const elsa_topology *t, const double *X, int32_t f, int32_t g)
{
    int got = elsa_mesh_face_pair_intersect(t, X, f, g);
    int want = q_face_degenerate(t, X, f) || q_face_degenerate(t, X, g) ? 0 : q_pair(t, X, f, g);
    if (got != want) {
        print_error("faces %d, %d: got %d, oracle %d; corners:\n", (int)f, (int)g, got, want);
        for (int s = 0; s < 2; s++)
            for (int k = 0; k < 3; k++) {
                const double *p = X + 3 * t->faces[3 * (s ? g : f) + k];
                print_error("  %d: %.17g %.17g %.17g\n", (int)t->faces[3 * (s ? g : f) + k], p[0],
                            p[1], p[2]);
            }
    }
    assert_int_equal(got, want);
}

/* check_pair for every pair of faces whose boxes overlap (the others meet
 * nothing); returns how many. */
static int64_t check_candidates(const elsa_topology *t, const double *X)
{
    double *box = face_boxes(t, X);
    int64_t checked = 0;
    for (int32_t f = 0; f < t->F; f++)
        for (int32_t g = f + 1; g < t->F; g++)
            if (boxes_meet(box, f, g)) {
                check_pair(t, X, f, g);
                checked++;
            }
    free(box);
    return checked;
}
#endif

#ifdef ELSA_TEST_GMP
#define REQUIRE_GMP() ((void)0)
#else
#define REQUIRE_GMP()                                                               \
    do {                                                                            \
        print_message("skipped: built without GMP (libgmp-dev) for the oracle\n"); \
        skip();                                                                     \
    } while (0)
#endif

/* ---- predicates --------------------------------------------------------- */

/* Random points in configurations where doubles fail: near-coplanar (a
 * fourth point computed in floating point on the plane of three), exactly
 * coplanar on a tilted plane, small integers, and magnitudes from 2^-190 to
 * 2^190 within one determinant. */
static void random_quad(uint64_t *st, int kind, double p[4][3])
{
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 3; k++)
            p[i][k] = elsa_splitmix64_uniform(st) * 2 - 1;
    if (kind == 0) {
        double s = elsa_splitmix64_uniform(st), r = elsa_splitmix64_uniform(st);
        for (int k = 0; k < 3; k++)
            p[3][k] = p[0][k] + s * (p[1][k] - p[0][k]) + r * (p[2][k] - p[0][k]);
    } else if (kind == 1) {
        for (int i = 0; i < 4; i++)
            on_plane(1 + elsa_splitmix64_uniform(st), 1 + elsa_splitmix64_uniform(st), p[i]);
    } else if (kind == 2) {
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 3; k++)
                p[i][k] = floor(elsa_splitmix64_uniform(st) * 5) - 2;
    } else {
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 3; k++)
                p[i][k] = ldexp(p[i][k], (int)(elsa_splitmix64_uniform(st) * 380) - 190);
        double s = elsa_splitmix64_uniform(st);
        for (int k = 0; k < 3; k++) /* also near-collinear in the big ones */
            p[3][k] = p[0][k] + s * (p[1][k] - p[0][k]);
    }
}

static void test_orient_exact(void **state)
{
    (void)state;
    REQUIRE_GMP();
#ifdef ELSA_TEST_GMP
    uint64_t st = 2385;
    int zeros = 0, naive_wrong = 0;
    for (int trial = 0; trial < 20000; trial++) {
        double p[4][3];
        random_quad(&st, trial % 4, p);
        int want = q_orient3d(p[0], p[1], p[2], p[3]);
        assert_int_equal(elsa_orient3d(p[0], p[1], p[2], p[3]), want);
        /* even permutation, same sign; odd, the opposite */
        assert_int_equal(elsa_orient3d(p[1], p[2], p[0], p[3]), want);
        assert_int_equal(elsa_orient3d(p[1], p[0], p[2], p[3]), -want);
        double a[2] = {p[0][0], p[0][1]}, b[2] = {p[1][0], p[1][1]}, c[2] = {p[3][0], p[3][1]};
        assert_int_equal(elsa_orient2d(a, b, c), q_orient2d(a, b, c));
        zeros += want == 0;
        double nv = naive_orient3d(p[0], p[1], p[2], p[3]);
        naive_wrong += (nv > 0) - (nv < 0) != want;
    }
    print_message("orient3d: 20000 exact against GMP, %d exactly coplanar, plain doubles "
                  "wrong on %d\n",
                  zeros, naive_wrong);
    assert_true(zeros > 1000);
    assert_true(naive_wrong > 100);
#endif
}

/* Random triangle pairs against the oracle: two separate faces, two faces
 * of a fan sharing one vertex, two sharing an edge. */
static void random_corners(uint64_t *st, int kind, double *X, int n)
{
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double u = elsa_splitmix64_uniform(st);
            if (kind == 0)
                X[3 * i + k] = floor(u * 5) * 0.5 - 1; /* a coarse lattice: touching */
            else
                X[3 * i + k] = u * 2 - 1;
        }
    if (kind == 1) /* the last corner on the plane of three others, rounded */
        for (int k = 0; k < 3; k++) {
            double s = elsa_splitmix64_uniform(st) * 0.8, r = elsa_splitmix64_uniform(st) * 0.8;
            X[3 * (n - 1) + k] = X[k] + s * (X[3 + k] - X[k]) + r * (X[6 + k] - X[k]);
        }
    if (kind == 2) /* all on the tilted plane z = x + y, exactly */
        for (int i = 0; i < n; i++)
            on_plane(X[3 * i], X[3 * i + 1], X + 3 * i);
}

static void test_triangle_pairs_oracle(void **state)
{
    (void)state;
    REQUIRE_GMP();
#ifdef ELSA_TEST_GMP
    /* fan of vertex 0: faces (0,1,2), (0,2,3), (0,3,4), (0,4,5); faces 0 and
     * 2 share vertex 0 only, faces 0 and 1 the edge (0, 2) */
    const int32_t fan[12] = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 5};
    elsa_topology *sep = topo(6, 2, two_faces), *fn = topo(6, 4, fan);
    uint64_t st = 917;
    int hits[3] = {0, 0, 0};
    for (int trial = 0; trial < 6000; trial++) {
        int kind = trial % 3;
        double X[18];
        random_corners(&st, kind, X, 6);
        check_pair(sep, X, 0, 1);
        hits[0] += elsa_mesh_face_pair_intersect(sep, X, 0, 1);
        check_pair(fn, X, 0, 2);
        hits[1] += elsa_mesh_face_pair_intersect(fn, X, 0, 2);
        /* the edge pair: corner 3 on the plane of face 0 in kinds 1 and 2 */
        double Y[18];
        memcpy(Y, X, sizeof Y);
        if (kind == 1)
            for (int k = 0; k < 3; k++)
                Y[9 + k] = Y[k] + 0.6 * (Y[3 + k] - Y[k]) + 0.3 * (Y[6 + k] - Y[k]);
        check_pair(fn, Y, 0, 1);
        hits[2] += elsa_mesh_face_pair_intersect(fn, Y, 0, 1);
    }
    print_message("triangle pairs: 18000 against the oracle; intersecting: %d separate, %d "
                  "sharing a vertex, %d sharing an edge\n",
                  hits[0], hits[1], hits[2]);
    for (int k = 0; k < 3; k++)
        assert_true(hits[k] > 100);
    elsa_topology_free(&sep);
    elsa_topology_free(&fn);
#endif
}

/* ---- touching configurations, built exactly ----------------------------- */

/* T1: a triangle on the tilted plane z = x + y with 50-bit coordinates, A
 * and B along the bottom (y about 1), C on top, counter-clockwise in xy. */
static void tilted_triangle(uint64_t *st, double T[9])
{
    on_plane(1 + 0.0625 * elsa_splitmix64_uniform(st), 1 + 0.0625 * elsa_splitmix64_uniform(st),
             T);
    on_plane(1.5 + 0.0625 * elsa_splitmix64_uniform(st),
             1 + 0.0625 * elsa_splitmix64_uniform(st), T + 3);
    on_plane(1.25 + 0.0625 * elsa_splitmix64_uniform(st),
             1.5 + 0.0625 * elsa_splitmix64_uniform(st), T + 6);
}

static void midpoint(const double *a, const double *b, double m[3])
{
    m[0] = 0.5 * (a[0] + b[0]); /* exact: 50-bit coordinates */
    m[1] = 0.5 * (a[1] + b[1]);
    m[2] = m[0] + m[1];
    assert_true(m[2] == 0.5 * (a[2] + b[2]));
}

/* A triangle from p and two offsets. */
static void from_offsets(const double p[3], const double u[3], const double v[3], double T[9])
{
    for (int k = 0; k < 3; k++) {
        T[k] = p[k];
        T[3 + k] = p[k] + u[k];
        T[6 + k] = p[k] + v[k];
    }
}

static void shift(double T[9], double dy)
{
    for (int i = 0; i < 3; i++) { /* (0, dy, dy) stays in the plane, exactly */
        T[3 * i + 1] += dy;
        T[3 * i + 2] += dy;
    }
}

static void test_vertex_on_face(void **state)
{
    (void)state;
    uint64_t st = 44;
    int naive_wrong = 0;
    for (int trial = 0; trial < 50; trial++) {
        double T1[9], p[3];
        tilted_triangle(&st, T1);
        on_plane((T1[0] + T1[3] + T1[6]) / 3, (T1[1] + T1[4] + T1[7]) / 3, p);
        assert_int_equal(elsa_orient3d(T1, T1 + 3, T1 + 6, p), 0);
        naive_wrong += naive_orient3d(T1, T1 + 3, T1 + 6, p) != 0;
        const double up[3] = {0.25, 0.125, 1}, up2[3] = {0.125, 0.25, 1};
        double T2[9];
        from_offsets(p, up, up2, T2);
        assert_int_equal(pair_count(T1, T2), 1); /* touching at p */
        T2[2] = nextafter(p[2], INFINITY);        /* one ulp above: apart */
        assert_int_equal(pair_count(T1, T2), 0);
        T2[2] = nextafter(p[2], -INFINITY); /* one ulp below: through */
        assert_int_equal(pair_count(T1, T2), 1);
    }
    print_message("vertex on face: plain doubles see the exact contact as off the plane in "
                  "%d of 50\n",
                  naive_wrong);
}

static void test_edge_crossing_edge(void **state)
{
    (void)state;
    uint64_t st = 45;
    for (int trial = 0; trial < 50; trial++) {
        double T1[9], m[3], T2[9];
        tilted_triangle(&st, T1);
        midpoint(T1, T1 + 3, m);
        /* T2: a vertical side through m (crossing the side AB of T1 at m), its
         * third corner in the plane, outside below AB */
        for (int k = 0; k < 3; k++) {
            T2[k] = m[k] + (k == 2 ? 0.5 : 0);
            T2[3 + k] = m[k] - (k == 2 ? 0.5 : 0);
        }
        T2[6] = m[0];
        T2[7] = m[1] - 0.125;
        T2[8] = m[2] - 0.125;
        assert_int_equal(pair_count(T1, T2), 1);
        shift(T2, -0x1p-51); /* outside by an ulp */
        assert_int_equal(pair_count(T1, T2), 0);
        shift(T2, 0x1p-50); /* inside by an ulp */
        assert_int_equal(pair_count(T1, T2), 1);
    }
}

static void test_coplanar(void **state)
{
    (void)state;
    uint64_t st = 46;
    for (int trial = 0; trial < 50; trial++) {
        double T1[9], m[3], T2[9];
        tilted_triangle(&st, T1);
        midpoint(T1, T1 + 3, m);
        /* overlap: into T1 from the middle of AB */
        const double in1[3] = {-0.0625, 0.125, 0.0625}, in2[3] = {0.0625, 0.125, 0.1875};
        from_offsets(m, in1, in2, T2);
        assert_int_equal(elsa_orient3d(T1, T1 + 3, T1 + 6, T2 + 3), 0);
        assert_int_equal(pair_count(T1, T2), 1);
        /* touching at one point: below AB, corner m on it */
        const double out1[3] = {-0.0625, -0.125, -0.1875}, out2[3] = {0.0625, -0.125, -0.0625};
        from_offsets(m, out1, out2, T2);
        assert_int_equal(pair_count(T1, T2), 1);
        shift(T2, -0x1p-51);
        assert_int_equal(pair_count(T1, T2), 0);
        shift(T2, 0x1p-50);
        assert_int_equal(pair_count(T1, T2), 1);
        /* a copy of T1 moved in its plane, far and near */
        memcpy(T2, T1, sizeof T2);
        shift(T2, -0.75);
        assert_int_equal(pair_count(T1, T2), 0);
        shift(T2, 0.5);
        assert_int_equal(pair_count(T1, T2), 1);
    }
}

/* A vertex 1e-17 from a plane through the origin: the determinant is 1e-33
 * of its terms. */
static void test_tiny_offsets(void **state)
{
    (void)state;
    uint64_t st = 47;
    int naive_wrong = 0;
    for (int trial = 0; trial < 50; trial++) {
        double T1[9];
        on_plane(-1 + 0.25 * elsa_splitmix64_uniform(&st),
                 -1 + 0.25 * elsa_splitmix64_uniform(&st), T1);
        on_plane(1 + 0.25 * elsa_splitmix64_uniform(&st), -0.25 * elsa_splitmix64_uniform(&st),
                 T1 + 3);
        on_plane(-0.25 * elsa_splitmix64_uniform(&st), 1 + 0.25 * elsa_splitmix64_uniform(&st),
                 T1 + 6);
        double p[3] = {3 * 0x1p-59, 5 * 0x1p-59, 0x1p-56}; /* on the plane, about 1e-17 */
        const double up[3] = {0.25, 0.125, 1}, up2[3] = {0.125, 0.25, 1};
        double T2[9];
        for (int d = -1; d <= 1; d++) {
            double q[3] = {p[0], p[1], d < 0 ? nextafter(p[2], -1) : d > 0 ? nextafter(p[2], 1) : p[2]};
            from_offsets(q, up, up2, T2);
            double nv = naive_orient3d(T1, T1 + 3, T1 + 6, q);
            naive_wrong += (nv > 0) - (nv < 0) != d;
            assert_int_equal(elsa_orient3d(T1, T1 + 3, T1 + 6, q), d);
            assert_int_equal(pair_count(T1, T2), d <= 0);
        }
    }
    print_message("1e-17 offsets: plain doubles give the wrong side in %d of 150\n", naive_wrong);
}

/* The tetrahedron's apex through a big triangle: its three sides cross it,
 * its base does not. */
static void test_known_count(void **state)
{
    (void)state;
    const double X[21] = {-3, -3, 0.0625, 4, -2.5, 0.0625, -2, 4, 0.0625, /* big triangle */
                          0.1, 0.2, 1.1, -0.9, -0.6, -1, 1.1, -0.7, -1, 0.2, 1.3, -1};
    const int32_t T[15] = {0, 1, 2, 3, 4, 5, 3, 5, 6, 3, 6, 4, 4, 6, 5};
    elsa_topology *t = topo(7, 5, T);
    uint8_t flags[5];
    elsa_intersect_report r = count(t, X, flags);
    assert_int_equal(r.pairs, 3);
    assert_int_equal(r.faces, 4);
    assert_int_equal(r.degenerate, 0);
    const uint8_t want[5] = {1, 1, 1, 1, 0};
    assert_memory_equal(flags, want, 5);
    check_against_brute_force(t, X);
    elsa_topology_free(&t);
}

/* ---- meshes ------------------------------------------------------------- */

static void test_closed_meshes_clean(void **state)
{
    (void)state;
    elsa_mesh *m[4] = {tu_icosphere(3), tu_ellipsoid(3, 2.385, 1, 0.61), tu_torus(40, 16, 1, 0.3),
                       tu_grid(20, 20)};
    for (int i = 0; i < 4; i++) {
        elsa_topology *t = topo_of(m[i]);
        uint8_t *flags = malloc((size_t)t->F);
        elsa_intersect_report r = count(t, m[i]->X, flags);
        assert_int_equal(r.pairs, 0);
        assert_int_equal(r.faces, 0);
        assert_int_equal(r.degenerate, 0);
        assert_true(r.candidates > 3 * (int64_t)t->F); /* the faces around each vertex */
        for (int32_t f = 0; f < t->F; f++)
            assert_int_equal(flags[f], 0);
        free(flags);
        elsa_topology_free(&t);
        elsa_mesh_free(&m[i]);
    }
}

/* Two copies of a mesh, the second moved by d, as one mesh. */
static elsa_mesh *two_copies(const elsa_mesh *a, const double d[3])
{
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(NULL, 2 * a->V, 2 * a->F, &m), ELSA_OK);
    for (int32_t i = 0; i < a->V; i++)
        for (int k = 0; k < 3; k++) {
            m->X[3 * i + k] = a->X[3 * i + k];
            m->X[3 * (a->V + i) + k] = a->X[3 * i + k] + d[k];
        }
    for (int32_t f = 0; f < 3 * a->F; f++) {
        m->faces[f] = a->faces[f];
        m->faces[3 * a->F + f] = a->faces[f] + a->V;
    }
    return m;
}

static void test_interpenetrating(void **state)
{
    (void)state;
    elsa_mesh *s = tu_icosphere(3);
    const double apart[3] = {2.5, 0.1, 0.05}, into[3] = {1.2, 0.1, 0.05};
    elsa_mesh *m = two_copies(s, apart);
    elsa_topology *t = topo_of(m);
    assert_int_equal(pairs_of(t, m->X), 0);
    elsa_mesh_free(&m);
    m = two_copies(s, into);
    assert_int_equal(check_against_brute_force(t, m->X) > 0, 1);
    /* every pair joins the two spheres, every flagged face crosses the other
     * sphere: its corners lie on both sides of it */
    uint8_t *flags = malloc((size_t)t->F);
    elsa_intersect_report r = count(t, m->X, flags);
    elsa_intersector *it = NULL;
    assert_int_equal(elsa_intersector_alloc(NULL, t, &it), ELSA_OK);
    assert_int_equal(elsa_intersector_self_intersections(NULL, it, m->X, NULL, NULL), ELSA_OK);
    int64_t n;
    const int32_t *p = elsa_intersector_pairs(it, &n);
    for (int64_t i = 0; i < n; i++) {
        assert_true(p[2 * i] < s->F && p[2 * i + 1] >= s->F);
        assert_true(i == 0 || p[2 * i - 2] < p[2 * i] ||
                    (p[2 * i - 2] == p[2 * i] && p[2 * i - 1] < p[2 * i + 1]));
    }
    for (int32_t f = 0; f < t->F; f++) {
        const double *c = f < s->F ? into : (const double[3]){0, 0, 0};
        int in = 0, out = 0;
        for (int k = 0; k < 3; k++) {
            const double *x = m->X + 3 * m->faces[3 * f + k];
            double r2 = 0;
            for (int j = 0; j < 3; j++)
                r2 += (x[j] - c[j]) * (x[j] - c[j]);
            in += r2 < 0.9;
            out += r2 > 1.1;
        }
        if (in == 3 || out == 3) /* well inside or outside the other: not flagged */
            assert_int_equal(flags[f], 0);
    }
    print_message("interpenetrating spheres (2 x %d faces): %lld pairs, %d faces, %lld "
                  "candidates\n",
                  (int)s->F, (long long)r.pairs, (int)r.faces, (long long)r.candidates);
    free(flags);
    elsa_intersector_free(&it);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_mesh_free(&s);
}

/* The top of an icosphere pushed down through the bottom: its fan passes
 * through faces it shares nothing with. */
static void test_pushed_through(void **state)
{
    (void)state;
    elsa_mesh *m = tu_icosphere(2);
    elsa_topology *t = topo_of(m);
    int32_t top = 0;
    for (int32_t v = 1; v < m->V; v++)
        if (m->X[3 * v + 2] > m->X[3 * top + 2])
            top = v;
    m->X[3 * top + 2] = -1.4;
    int64_t n = check_against_brute_force(t, m->X);
    assert_true(n > 0);
    elsa_intersector *it = NULL;
    assert_int_equal(elsa_intersector_alloc(NULL, t, &it), ELSA_OK);
    assert_int_equal(elsa_intersector_self_intersections(NULL, it, m->X, NULL, NULL), ELSA_OK);
    const int32_t *p = elsa_intersector_pairs(it, NULL);
    for (int64_t i = 0; i < n; i++) { /* each pair: a face of the fan and one far below */
        const int32_t *A = m->faces + 3 * p[2 * i], *B = m->faces + 3 * p[2 * i + 1];
        int fa = A[0] == top || A[1] == top || A[2] == top;
        int fb = B[0] == top || B[1] == top || B[2] == top;
        assert_true(fa != fb);
    }
    print_message("pushed-through icosphere: %lld pairs\n", (long long)n);
    elsa_intersector_free(&it);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

/* A fan of six faces around vertex 0: flat it meets itself only at shared
 * vertices and edges; with side (3, 4) dipping through face (0, 1, 2) the
 * faces (0, 1, 2) and (0, 3, 4), which share vertex 0 only, intersect. */
static void test_fan_folded(void **state)
{
    (void)state;
    int32_t T[18];
    double X[21] = {0, 0, 0};
    for (int i = 0; i < 6; i++) {
        X[3 * (i + 1)] = cos(M_PI / 3 * i);
        X[3 * (i + 1) + 1] = sin(M_PI / 3 * i);
        X[3 * (i + 1) + 2] = 0;
        T[3 * i] = 0;
        T[3 * i + 1] = 1 + i;
        T[3 * i + 2] = 1 + (i + 1) % 6;
    }
    elsa_topology *t = topo(7, 6, T);
    assert_int_equal(pairs_of(t, X), 0);
    double Y[21];
    memcpy(Y, X, sizeof Y);
    const double v3[3] = {0.3, 0.5, 0.2}, v4[3] = {0.5, 0.3, -0.2};
    memcpy(Y + 9, v3, sizeof v3);
    memcpy(Y + 12, v4, sizeof v4);
    assert_int_equal(elsa_mesh_face_pair_intersect(t, Y, 0, 2), 1);
    check_against_brute_force(t, Y);
    /* the side (3, 4) now touching face (0, 1, 2) exactly at the point
     * (0.5, 0.25, 0) of it: still more than the shared vertex */
    const double w3[3] = {0.5, 0.25, 0.25}, w4[3] = {0.5, 0.25, -0.25};
    memcpy(Y + 9, w3, sizeof w3);
    memcpy(Y + 12, w4, sizeof w4);
    assert_int_equal(elsa_mesh_face_pair_intersect(t, Y, 0, 2), 1);
    /* and lifted just clear of it, apart but for vertex 0 */
    Y[14] = 0x1p-60;
    assert_int_equal(elsa_mesh_face_pair_intersect(t, Y, 0, 2), 0);
    check_against_brute_force(t, Y);
    elsa_topology_free(&t);
}

/* Two faces on an edge: folded flat onto each other they overlap; flat
 * open, or bent, they meet in the edge only; corner 3 on the edge's line
 * makes face 1 degenerate. */
static void test_folded_flat(void **state)
{
    (void)state;
    const int32_t T[6] = {0, 1, 2, 1, 0, 3};
    elsa_topology *t = topo(4, 2, T);
    uint64_t st = 48;
    for (int trial = 0; trial < 20; trial++) {
        double X[12], Tr[9];
        tilted_triangle(&st, Tr);
        memcpy(X, Tr, sizeof Tr);
        double m[3];
        midpoint(Tr, Tr + 3, m);
        /* corner 3 in the plane, on corner 2's side: folded flat */
        on_plane(m[0] + 0.03125, m[1] + 0.125, X + 9);
        uint8_t flags[2];
        elsa_intersect_report r = count(t, X, flags);
        assert_int_equal(r.pairs, 1);
        assert_int_equal(flags[0], ELSA_INTERSECT_PAIR);
        assert_int_equal(flags[1], ELSA_INTERSECT_PAIR);
        /* on the other side: the open, flat configuration */
        on_plane(m[0] + 0.03125, m[1] - 0.125, X + 9);
        assert_int_equal(pairs_of(t, X), 0);
        /* folded back but an ulp off the plane */
        on_plane(m[0] + 0.03125, m[1] + 0.125, X + 9);
        X[11] = nextafter(X[11], 10);
        assert_int_equal(pairs_of(t, X), 0);
        /* on the line of the edge: face 1 degenerate, counted apart */
        memcpy(X + 9, m, sizeof m);
        r = count(t, X, flags);
        assert_int_equal(r.pairs, 0);
        assert_int_equal(r.degenerate, 1);
        assert_int_equal(flags[0], 0);
        assert_int_equal(flags[1], ELSA_INTERSECT_DEGENERATE);
    }
    elsa_topology_free(&t);
}

/* Crumpled small meshes: the tree against brute force, and every pair
 * against the oracle where GMP is there. */
static void test_random_meshes(void **state)
{
    (void)state;
    int64_t total = 0;
    for (int seed = 0; seed < 12; seed++) {
        elsa_mesh *m = seed % 3 == 2 ? tu_grid(7, 6) : tu_icosphere(1 + seed % 2);
        if (seed % 3 == 2) { /* on a lattice of 0.25: coplanar, touching, degenerate */
            uint64_t st = 100 + seed;
            for (int32_t i = 0; i < 3 * m->V; i++)
                m->X[i] = grid(m->X[i] * 2 + (elsa_splitmix64_uniform(&st) - 0.5) * 1.5, 2);
        } else {
            tu_jitter(m, seed < 6 ? 0.2 : 0.45, 500 + seed);
        }
        elsa_topology *t = topo_of(m);
        total += check_against_brute_force(t, m->X);
#ifdef ELSA_TEST_GMP
        check_candidates(t, m->X);
#endif
        elsa_topology_free(&t);
        elsa_mesh_free(&m);
    }
    print_message("random meshes: %lld intersecting pairs in all, tree = brute force%s\n",
                  (long long)total,
#ifdef ELSA_TEST_GMP
                  " = oracle"
#else
                  ""
#endif
    );
    assert_true(total > 100);
}

/* One intersector over several position sets gives the one-shot results. */
static void test_reuse(void **state)
{
    (void)state;
    elsa_mesh *m = tu_icosphere(2);
    elsa_topology *t = topo_of(m);
    elsa_intersector *it = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_intersector_alloc(ctx, t, &it), ELSA_OK);
    double *X = malloc(sizeof(double) * 3 * (size_t)m->V);
    for (int round = 0; round < 6; round++) {
        memcpy(X, m->X, sizeof(double) * 3 * (size_t)m->V);
        elsa_mesh tmp = {m->V, m->F, X, m->faces};
        tu_jitter(&tmp, 0.05 * round, 77 + round);
        elsa_intersect_report a = count(t, X, NULL), b;
        assert_int_equal(elsa_intersector_self_intersections(ctx, it, X, NULL, &b), ELSA_OK);
        assert_int_equal(a.pairs, b.pairs);
        assert_int_equal(a.faces, b.faces);
        assert_int_equal(a.candidates, b.candidates);
        assert_true(b.seconds >= 0);
    }
    free(X);
    elsa_intersector_free(&it);
    elsa_intersector_free(&it); /* NULL-safe */
    elsa_intersector_free(NULL);
    elsa_context_free(&ctx);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

/* ---- errors ------------------------------------------------------------- */

static void test_refusals(void **state)
{
    (void)state;
    elsa_mesh *m = tu_icosphere(1);
    elsa_topology *t = topo_of(m);
    elsa_context *ctx = elsa_context_alloc();
    const double bad[5] = {NAN, INFINITY, -INFINITY, 1e70, -3e-70};
    for (int i = 0; i < 5; i++) {
        double saved = m->X[3 * 17 + 1];
        m->X[3 * 17 + 1] = bad[i];
        assert_int_equal(elsa_mesh_self_intersections(ctx, t, m->X, NULL, NULL), ELSA_EINPUT);
        const char *msg = elsa_context_message(ctx);
        print_message("%s\n", msg);
        assert_non_null(strstr(msg, "vertex 17"));
        assert_non_null(strstr(msg, "coordinate y"));
        m->X[3 * 17 + 1] = saved;
    }
    /* in range: the limits themselves and zero */
    m->X[0] = 0x1p200;
    m->X[1] = 0x1p-200;
    m->X[2] = 0;
    assert_int_equal(elsa_mesh_self_intersections(ctx, t, m->X, NULL, NULL), ELSA_OK);
    assert_int_equal(elsa_mesh_self_intersections(ctx, NULL, m->X, NULL, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_mesh_self_intersections(ctx, t, NULL, NULL, NULL), ELSA_EUSAGE);
    elsa_intersector *it = NULL;
    assert_int_equal(elsa_intersector_alloc(ctx, NULL, &it), ELSA_EUSAGE);
    assert_int_equal(elsa_intersector_alloc(ctx, t, NULL), ELSA_EUSAGE);
    assert_int_equal(elsa_intersector_self_intersections(ctx, NULL, m->X, NULL, NULL),
                     ELSA_EUSAGE);
    int64_t n = 5;
    assert_null(elsa_intersector_pairs(NULL, &n));
    assert_int_equal(n, 0);
    elsa_context_free(&ctx);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

/* Every allocation failing in turn: ELSA_ENOMEM, nothing leaked (the
 * sanitizer build checks), and the first call that gets all it asks for
 * gives the full answer.  The crumpled sphere outgrows the first pair
 * buffer, so its growth fails too. */
static void test_allocation_failures(void **state)
{
    (void)state;
    elsa_mesh *m = tu_icosphere(2);
    tu_jitter(m, 0.45, 9);
    elsa_topology *t = topo_of(m);
    elsa_intersect_report want = count(t, m->X, NULL), got;
    assert_true(want.pairs > 200);
    elsa_context *ctx = elsa_context_alloc();
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_mesh_self_intersections(ctx, t, m->X, NULL, &got), ELSA_OK);
    long total = elsa_context_fail_allocation(ctx, 0, 0);
    assert_true(total > 10);
    for (long i = 1; i <= total; i++) {
        elsa_context_fail_allocation(ctx, i, 1);
        assert_int_equal(elsa_mesh_self_intersections(ctx, t, m->X, NULL, &got), ELSA_ENOMEM);
        elsa_context_fail_allocation(ctx, 0, 0);
    }
    elsa_context_fail_allocation(ctx, total + 1, 1);
    assert_int_equal(elsa_mesh_self_intersections(ctx, t, m->X, NULL, &got), ELSA_OK);
    assert_int_equal(got.pairs, want.pairs);
    /* the intersector: its allocation, then its pair buffer in a call */
    elsa_intersector *it = NULL;
    for (long i = 1;; i++) {
        elsa_context_fail_allocation(ctx, i, 1);
        int rc = elsa_intersector_alloc(ctx, t, &it);
        elsa_context_fail_allocation(ctx, 0, 0);
        if (rc == ELSA_OK)
            break;
        assert_int_equal(rc, ELSA_ENOMEM);
        assert_null(it);
    }
    elsa_context_fail_allocation(ctx, 1, 1);
    assert_int_equal(elsa_intersector_self_intersections(ctx, it, m->X, NULL, &got),
                     ELSA_ENOMEM);
    int64_t n = -1;
    elsa_intersector_pairs(it, &n);
    assert_int_equal(n, 0);
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_intersector_self_intersections(ctx, it, m->X, NULL, &got), ELSA_OK);
    assert_int_equal(got.pairs, want.pairs);
    elsa_intersector_free(&it);
    elsa_context_free(&ctx);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

/* ---- real meshes -------------------------------------------------------- */

static void count_real(const char *dir, const char *const *names, int n, int oracle_first)
{
    elsa_context *ctx = elsa_context_alloc();
    for (int i = 0; i < n; i++) {
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        elsa_mesh *m = NULL;
        if (elsa_mesh_read(ctx, path, NULL, &m, NULL))
            fail_msg("%s", elsa_context_message(ctx));
        elsa_topology *t = topo_of(m);
        elsa_intersect_report r = count(t, m->X, NULL);
        print_message("%s: %d faces, %lld intersecting pairs, %d faces in them, %d degenerate, "
                      "%lld candidates, %.1f ms\n",
                      names[i], (int)t->F, (long long)r.pairs, (int)r.faces, (int)r.degenerate,
                      (long long)r.candidates, 1e3 * r.seconds);
        if (i == 0 && oracle_first) {
            assert_int_equal(check_against_brute_force(t, m->X), r.pairs);
#ifdef ELSA_TEST_GMP
            print_message("%s: all %lld box-overlapping pairs agree with the oracle\n", names[i],
                          (long long)check_candidates(t, m->X));
#endif
        }
        elsa_topology_free(&t);
        elsa_mesh_free(&m);
    }
    elsa_context_free(&ctx);
}

static void test_real_hands(void **state)
{
    (void)state;
    char dir[4096];
    TU_REQUIRE_DATA("hand-gestures", dir);
    const char *names[4] = {"0.off", "3.off", "9.off", "13.off"};
    count_real(dir, names, 4, 1);
}

static void test_real_horses(void **state)
{
    (void)state;
    char dir[4096];
    TU_REQUIRE_DATA("horse-poses", dir);
    const char *names[3] = {"horse-reference.obj", "horse-01.obj", "horse-07.obj"};
    count_real(dir, names, 3, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_orient_exact),
        cmocka_unit_test(test_triangle_pairs_oracle),
        cmocka_unit_test(test_vertex_on_face),
        cmocka_unit_test(test_edge_crossing_edge),
        cmocka_unit_test(test_coplanar),
        cmocka_unit_test(test_tiny_offsets),
        cmocka_unit_test(test_known_count),
        cmocka_unit_test(test_closed_meshes_clean),
        cmocka_unit_test(test_interpenetrating),
        cmocka_unit_test(test_pushed_through),
        cmocka_unit_test(test_fan_folded),
        cmocka_unit_test(test_folded_flat),
        cmocka_unit_test(test_random_meshes),
        cmocka_unit_test(test_reuse),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_allocation_failures),
        cmocka_unit_test(test_real_hands),
        cmocka_unit_test(test_real_horses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
