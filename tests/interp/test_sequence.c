/* Paths, clamping and sequences (lib/interp: path.h, clamp.h, sequence.h). */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth.h"

/* ---- helpers --------------------------------------------------------------- */

typedef struct pair {
    elsa_synth_set *set;
    elsa_mesh *A, *B;
    elsa_topology *t;
} pair;

static void pair_synth(pair *p, const char *kind, int32_t vertices, int32_t ia, int32_t ib)
{
    memset(p, 0, sizeof *p);
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.vertices = vertices;
    int rc;
    if (!strcmp(kind, "arm"))
        rc = elsa_synth_arm(NULL, &so, &p->set);
    else {
        so.steps = 4;
        so.angle = 60;
        rc = elsa_synth_bend(NULL, &so, &p->set);
    }
    assert_int_equal(rc, ELSA_OK);
    assert_int_equal(elsa_synth_set_mesh(NULL, p->set, ia, &p->A), ELSA_OK);
    assert_int_equal(elsa_synth_set_mesh(NULL, p->set, ib, &p->B), ELSA_OK);
    assert_int_equal(elsa_topology_alloc(NULL, p->A->V, p->A->F, p->A->faces, &p->t), ELSA_OK);
}

static void pair_free(pair *p)
{
    elsa_mesh_free(&p->A);
    elsa_mesh_free(&p->B);
    elsa_topology_free(&p->t);
    elsa_synth_set_free(&p->set);
}

/* Diagonal of the bounding box. */
static double diag(int32_t V, const double *X)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int32_t i = 0; i < V; i++)
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(lo[c], X[3 * i + c]);
            hi[c] = fmax(hi[c], X[3 * i + c]);
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* RMS distance of X to Y after rigidly aligning a copy of X onto Y. */
static double aligned_rms(int32_t V, const double *X, const double *Y)
{
    double *C = malloc(sizeof(double) * 3 * (size_t)V), rms = -1;
    assert_non_null(C);
    memcpy(C, X, sizeof(double) * 3 * (size_t)V);
    assert_int_equal(elsa_rigid_align(NULL, V, C, Y, &rms), ELSA_OK);
    free(C);
    return rms;
}

/* Runs a whole sequence; frames into Xs (n x 3V), reports into r. */
static void run(const elsa_topology *t, int K, const double *const *X,
                const elsa_interp_options *o, const elsa_interp_path *p, double *Xs,
                double *Ls, elsa_interp_frame *r)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_interp *s = NULL;
    assert_int_equal(elsa_interp_alloc(ctx, t, K, X, o, &s), ELSA_OK);
    assert_int_equal(elsa_interp_start(ctx, s, p), ELSA_OK);
    const size_t V3 = 3 * (size_t)t->V, E = (size_t)t->E;
    for (int32_t i = 0; i < p->n; i++) {
        int rc = elsa_interp_next(ctx, s, Xs + i * V3, Ls ? Ls + i * E : NULL, &r[i]);
        if (rc)
            print_message("frame %d: %s\n", i, elsa_context_message(ctx));
        assert_int_equal(rc, ELSA_OK);
        assert_int_equal(r[i].index, i);
    }
    double dummy[3];
    assert_int_equal(elsa_interp_next(ctx, s, dummy, NULL, NULL), ELSA_EUSAGE);
    elsa_interp_free(&s);
    elsa_interp_free(&s); /* NULL-safe */
    elsa_context_free(&ctx);
}

/* ---- paths ----------------------------------------------------------------- */

static void test_linear_path(void **st)
{
    (void)st;
    elsa_interp_path *p = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, 7, 0, 1, &p), ELSA_OK);
    assert_int_equal(p->n, 7);
    assert_int_equal(p->K, 2);
    assert_true(p->w[0] == 1 && p->w[1] == 0);   /* exactly A */
    assert_true(p->w[12] == 0 && p->w[13] == 1); /* exactly B */
    assert_double_equal(p->w[2 * 3 + 1], 0.5, 1e-15);
    assert_int_equal(elsa_interp_path_check(NULL, p, 1e-15), ELSA_OK);
    elsa_interp_path_free(&p);
    elsa_interp_path_free(&p);
    assert_int_equal(elsa_interp_path_linear(NULL, 5, -0.5, 1.5, &p), ELSA_OK);
    assert_double_equal(p->w[0], 1.5, 1e-15);
    assert_double_equal(p->w[9], 1.5, 1e-15);
    elsa_interp_path_free(&p);
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_interp_path_linear(ctx, 0, 0, 1, &p), ELSA_EUSAGE);
    assert_int_equal(elsa_interp_path_linear(ctx, 3, NAN, 1, &p), ELSA_EUSAGE);
    elsa_context_free(&ctx);
}

static void test_bilinear(void **st)
{
    (void)st;
    double w[4];
    const double corners[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    for (int c = 0; c < 4; c++) {
        elsa_interp_bilinear_weights(corners[c][0], corners[c][1], w);
        for (int k = 0; k < 4; k++)
            assert_double_equal(w[k], k == c ? 1.0 : 0.0, 0);
    }
    /* the circle through the four corners, from (0,0): frames land on A, B, D, C */
    elsa_interp_path *p = NULL;
    assert_int_equal(elsa_interp_path_bilinear(NULL, 4, 0.5, 0.5, sqrt(0.5), -0.75 * M_PI, &p),
                     ELSA_OK);
    const int corner_of_frame[4] = {0, 1, 3, 2};
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 4; k++)
            assert_double_equal(p->w[4 * i + k], k == corner_of_frame[i] ? 1.0 : 0.0, 1e-12);
    elsa_interp_path_free(&p);
    /* the inscribed circle: weights sum to 1, stay in [0, 1], the point
     * (u, v) is recovered from the weights (u = w1 + w3, v = w2 + w3) */
    assert_int_equal(elsa_interp_path_bilinear(NULL, 37, 0.5, 0.5, 0.5, 0.3, &p), ELSA_OK);
    for (int i = 0; i < 37; i++) {
        const double *x = p->w + 4 * i;
        assert_double_equal(x[0] + x[1] + x[2] + x[3], 1.0, 1e-15);
        for (int k = 0; k < 4; k++)
            assert_true(x[k] >= -1e-15 && x[k] <= 1 + 1e-15);
        double u = x[1] + x[3], v = x[2] + x[3], phi = 0.3 + 2 * M_PI * i / 37;
        assert_double_equal(u, 0.5 + 0.5 * cos(phi), 1e-14);
        assert_double_equal(v, 0.5 + 0.5 * sin(phi), 1e-14);
    }
    assert_int_equal(elsa_interp_path_check(NULL, p, 1e-14), ELSA_OK);
    elsa_interp_path_free(&p);
    /* r > 0.5 leaves the square: negative weights (extrapolation) */
    assert_int_equal(elsa_interp_path_bilinear(NULL, 8, 0.5, 0.5, 0.9, 0, &p), ELSA_OK);
    int negative = 0;
    for (int i = 0; i < 32; i++)
        negative += p->w[i] < 0;
    assert_true(negative > 0);
    elsa_interp_path_free(&p);
    assert_int_equal(elsa_interp_path_bilinear(NULL, 8, 0.5, 0.5, -1, 0, &p), ELSA_EUSAGE);
}

static void test_spline(void **st)
{
    (void)st;
    const double P[4 * 3] = {0.7, 0.2, 0.1, 0.15, 0.75, 0.1, 0.1, 0.3, 0.6, 0.385, 0.3, 0.315};
    elsa_interp_path *p = NULL;
    assert_int_equal(elsa_interp_path_spline(NULL, 40, 4, P, &p), ELSA_OK);
    for (int i = 0; i < 40; i++) {
        const double *w = p->w + 3 * i;
        assert_double_equal(w[0] + w[1] + w[2], 1.0, 1e-15);
    }
    /* through every point: frame 10 j is P_j */
    for (int j = 0; j < 4; j++)
        for (int k = 0; k < 3; k++)
            assert_double_equal(p->w[3 * (10 * j) + k], P[3 * j + k], 1e-15);
    /* closed and smooth: the step from the last frame back to the first is
     * like the other steps */
    double step_last = 0, step_max = 0;
    for (int i = 0; i < 40; i++) {
        const double *a = p->w + 3 * i, *b = p->w + 3 * ((i + 1) % 40);
        double d = fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]);
        step_max = fmax(step_max, d);
        if (i == 39)
            step_last = d;
    }
    assert_true(step_last <= step_max);
    assert_true(step_max < 0.2);
    double w[3];
    elsa_interp_spline_point(4, P, 4.0 + 2.0, w); /* periodic */
    assert_double_equal(w[1], P[7], 1e-15);
    elsa_interp_path_free(&p);
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_interp_path_spline(ctx, 10, 2, P, &p), ELSA_EUSAGE);
    const double bad[9] = {0.5, 0.5, 0.5, 0.2, 0.3, 0.5, 0.1, 0.1, 0.8};
    assert_int_equal(elsa_interp_path_spline(ctx, 10, 3, bad, &p), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "through-point 1"));
    elsa_context_free(&ctx);
}

static void test_csv(void **st)
{
    (void)st;
    char dir[512], path[700];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/w.csv", dir);
    tu_write_file(path, "wA, wB\r\n# a comment\n1,0\n\n 0.25 , 0.75\n-0.5,1.5\n");
    elsa_interp_path *p = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_interp_path_csv(ctx, path, 2, &p), ELSA_OK);
    assert_int_equal(p->n, 3);
    assert_double_equal(p->w[3], 0.75, 1e-15);
    assert_double_equal(p->w[4], -0.5, 1e-15);
    elsa_interp_path_free(&p);
    /* errors name the file and the line */
    struct {
        const char *text, *want;
        int rc;
    } cases[] = {
        {"1,0\n0.5,0.5,0\n", "line 2: 3 weights, expected 2", ELSA_EINPUT},
        {"1,0\n0.5,0.6\n", "line 2: weights sum to 1.1", ELSA_EINPUT},
        {"a,b\n1,x\n", "line 2: 'x' is not a number", ELSA_EINPUT},
        {"a,b\n", "no rows", ELSA_EINPUT},
        {"1,0\n1,nan\n", "line 2", ELSA_EINPUT},
    };
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        tu_write_file(path, cases[c].text);
        assert_int_equal(elsa_interp_path_csv(ctx, path, 2, &p), cases[c].rc);
        if (!strstr(elsa_context_message(ctx), cases[c].want))
            print_message("message: %s\n", elsa_context_message(ctx));
        assert_non_null(strstr(elsa_context_message(ctx), cases[c].want));
        assert_non_null(strstr(elsa_context_message(ctx), "w.csv"));
    }
    snprintf(path, sizeof path, "%s/absent.csv", dir);
    assert_int_equal(elsa_interp_path_csv(ctx, path, 2, &p), ELSA_EIO);
    elsa_context_free(&ctx);
    tu_rmdir_all(dir);
}

/* ---- clamping ---------------------------------------------------------------- */

static void test_clamp(void **st)
{
    (void)st;
    elsa_mesh *m = tu_icosphere(1);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, m->V, m->F, m->faces, &t), ELSA_OK);
    double *L = malloc(sizeof(double) * (size_t)t->E), *L0 = malloc(sizeof(double) * (size_t)t->E);
    elsa_mesh_edge_lengths(t, m->X, L);
    memcpy(L0, L, sizeof(double) * (size_t)t->E);
    /* stretch one edge of face 5 beyond the other two, zero another */
    int32_t e5 = t->face_edges[3 * 5];
    L[e5] = 2.385 * (L[t->face_edges[3 * 5 + 1]] + L[t->face_edges[3 * 5 + 2]]);
    int32_t ez = t->face_edges[3 * 40 + 1];
    L[ez] = -0.3;
    elsa_context *ctx = elsa_context_alloc();
    int32_t nbad = 0;
    assert_int_equal(elsa_mesh_lengths_check(ctx, t, L, &nbad), ELSA_EINPUT);
    elsa_clamp_report r;
    assert_int_equal(elsa_interp_clamp(ctx, t, L, 1e-3, &r), ELSA_OK);
    assert_int_equal(elsa_mesh_lengths_check(ctx, t, L, &nbad), ELSA_OK);
    assert_int_equal(r.nonpositive, 1);
    print_message("clamp: %d bad faces, %d clamped faces, %d edges, %d passes\n", r.bad_faces,
                  r.clamped_faces, r.clamped_edges, r.passes);
    assert_true(r.clamped_faces >= 1); /* one shortening mends both faces of the edge */
    assert_true(r.bad_faces >= 2);
    assert_true(r.first_bad_face >= 0);
    /* lengths only shrink (besides the raised one), and good faces far from
     * the bad edges are untouched */
    int32_t changed = 0;
    for (int32_t e = 0; e < t->E; e++) {
        if (e == ez)
            continue;
        if (e != e5 && L[e] != L0[e])
            changed++;
        assert_true(e == e5 ? L[e] < 2.385 : L[e] <= L0[e]);
    }
    assert_true(changed <= r.clamped_edges);
    assert_true(changed < t->E / 4);
    assert_int_equal(elsa_interp_clamp(ctx, t, L, 0.7, &r), ELSA_EUSAGE);
    elsa_context_free(&ctx);
    free(L);
    free(L0);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
}

/* ---- sequences --------------------------------------------------------------- */

/* The sequence begins at A and ends at B up to a rigid motion; consecutive
 * frames are aligned (no drift): frame 0 sits on A itself. */
static void test_ends_at_inputs(void **st)
{
    (void)st;
    pair p;
    pair_synth(&p, "arm", 700, 0, 2); /* straight -> arc bend, closed */
    const int n = 9;
    const size_t V3 = 3 * (size_t)p.t->V;
    double *Xs = malloc(sizeof(double) * V3 * n);
    elsa_interp_frame r[9];
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, n, 0, 1, &path), ELSA_OK);
    const double *X[2] = {p.A->X, p.B->X};
    elsa_interp_options o = elsa_interp_options_default();
    run(p.t, 2, X, &o, path, Xs, NULL, r);
    double d = diag(p.t->V, p.A->X);
    /* reported tolerances at the ends: the inputs are realisable exactly */
    assert_true(r[0].max_rel < 1e-8 && r[n - 1].max_rel < 1e-8);
    /* frame 0 is A itself (aligned to it), the last is B up to a rigid motion */
    double rms0 = 0;
    for (size_t c = 0; c < V3; c++)
        rms0 += (Xs[c] - p.A->X[c]) * (Xs[c] - p.A->X[c]);
    rms0 = sqrt(rms0 / p.t->V);
    double rms1 = aligned_rms(p.t->V, Xs + (n - 1) * V3, p.B->X);
    print_message("frame 0 vs A: %.3g, last vs B (aligned): %.3g (diagonal %.3g)\n", rms0, rms1,
                  d);
    assert_true(rms0 < 1e-7 * d);
    assert_true(rms1 < 1e-7 * d);
    for (int i = 0; i < n; i++) {
        assert_int_equal(r[i].kind, ELSA_FRAME_KEY);
        assert_true(r[i].max_rel < 0.05);
        assert_true(r[i].rms_rel < 0.005);
        assert_int_equal(r[i].flipped, 0);
        assert_true(r[i].volume > 0);
        /* no drift: each frame sits where the previous one was */
        if (i > 0) {
            double raw = 0;
            for (size_t c = 0; c < V3; c++) {
                double dd = Xs[i * V3 + c] - Xs[(i - 1) * V3 + c];
                raw += dd * dd;
            }
            raw = sqrt(raw / p.t->V);
            /* already aligned: aligning again gains nothing */
            assert_true(raw <= aligned_rms(p.t->V, Xs + i * V3, Xs + (i - 1) * V3) * (1 + 1e-6) +
                                   1e-12 * d);
        }
    }
    free(Xs);
    elsa_interp_path_free(&path);
    pair_free(&p);
}

/* Warm start (predict / previous) and key frames agree with cold, full
 * embedding within the tolerances the frames report. */
static void test_warm_and_key_agree(void **st)
{
    (void)st;
    pair p;
    pair_synth(&p, "bend", 650, 0, 3); /* ellipsoid bent by 60 degrees */
    const int n = 11;
    const size_t V3 = 3 * (size_t)p.t->V, E = (size_t)p.t->E;
    double *Xc = malloc(sizeof(double) * V3 * n), *Xw = malloc(sizeof(double) * V3 * n),
           *Xk = malloc(sizeof(double) * V3 * n), *Lc = malloc(sizeof(double) * E * n);
    elsa_interp_frame rc[11], rw[11], rk[11];
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, n, 0, 1, &path), ELSA_OK);
    const double *X[2] = {p.A->X, p.B->X};
    elsa_interp_options o = elsa_interp_options_default();
    o.warm = ELSA_WARM_NONE;
    run(p.t, 2, X, &o, path, Xc, Lc, rc);
    double d = diag(p.t->V, p.A->X);
    for (int warm = ELSA_WARM_PREDICT; warm <= ELSA_WARM_ANCHORED; warm++) {
        if (warm == ELSA_WARM_NONE)
            continue;
        o.warm = warm;
        run(p.t, 2, X, &o, path, Xw, NULL, rw);
        for (int i = 0; i < n; i++) {
            double dist = aligned_rms(p.t->V, Xw + i * V3, Xc + i * V3);
            double tol = (rw[i].max_rel + rc[i].max_rel) * d + 1e-9 * d;
            if (dist > tol)
                print_message("warm %d frame %d: %.3g > %.3g\n", warm, i, dist, tol);
            assert_true(dist <= tol);
            assert_true(fabs(rw[i].max_rel - rc[i].max_rel) <= rw[i].max_rel + 1e-9);
        }
    }
    o.warm = ELSA_WARM_PREDICT;
    o.keyframe_every = 4; /* keys 0, 4, 8, 10 */
    run(p.t, 2, X, &o, path, Xk, NULL, rk);
    double worst = 0;
    for (int i = 0; i < n; i++) {
        int key = i % 4 == 0 || i == n - 1;
        assert_int_equal(rk[i].kind, key ? ELSA_FRAME_KEY : ELSA_FRAME_FILL);
        double dist = aligned_rms(p.t->V, Xk + i * V3, Xc + i * V3);
        double tol = (rk[i].max_rel + rc[i].max_rel) * d + 1e-9 * d;
        worst = fmax(worst, dist / d);
        if (dist > tol)
            print_message("key frame run, frame %d: %.3g > %.3g\n", i, dist, tol);
        assert_true(dist <= tol);
        assert_true(rk[i].max_rel < 0.05);
        assert_true(rk[i].rms_rel < 0.005);
        if (key)
            assert_true(rk[i].max_rel < 1e-4);
        /* each fill frame's reported errors are its own, against the targets */
        if (!key) {
            double rms, mx;
            elsa_embed_length_errors(p.t, Xk + i * V3, Lc + i * E, &rms, &mx, NULL, NULL);
            assert_double_equal(mx, rk[i].max_rel, 1e-15);
            assert_double_equal(rms, rk[i].rms_rel, 1e-15);
        }
    }
    print_message("key frames every 4: max distance to full embedding %.3g of the diagonal\n",
                  worst);
    free(Xc);
    free(Xw);
    free(Xk);
    free(Lc);
    elsa_interp_path_free(&path);
    pair_free(&p);
}

/* A poor frame also tries the vertex-interpolated mesh, polished, and polishes
 * the better of the two further (both forced here by a tiny retry
 * threshold, on the frames not already exact): the first in-between fits at
 * least as well, every report matches its mesh, and the ends are still the inputs. */
static void test_vertex_candidate(void **st)
{
    (void)st;
    pair p;
    pair_synth(&p, "arm", 600, 0, 1); /* straight -> LBS bend: not isometric */
    const int n = 5;
    const size_t V3 = 3 * (size_t)p.t->V, E = (size_t)p.t->E;
    double *X0 = malloc(sizeof(double) * V3 * n), *X1 = malloc(sizeof(double) * V3 * n);
    double *L1 = malloc(sizeof(double) * E * n);
    elsa_interp_frame r0[5], r1[5];
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, n, 0, 1, &path), ELSA_OK);
    const double *X[2] = {p.A->X, p.B->X};
    elsa_interp_options o = elsa_interp_options_default();
    o.plausible = 0; /* the plain embedder's retries are what is tested */
    o.embed.retry_threshold = 0;
    run(p.t, 2, X, &o, path, X0, NULL, r0);
    o.embed.retry_threshold = 1e-9;
    run(p.t, 2, X, &o, path, X1, L1, r1);
    int extended = 0;
    for (int i = 0; i < n; i++) {
        int inner = i > 0 && i < n - 1;
        assert_true(r0[i].retried < 4);
        /* every poor in-between frame tries the candidate; one whose dihedral
         * solve is already exact needs none */
        if (inner)
            assert_true(r1[i].retried >= 4 || r1[i].max_rel <= 1e-9);
        else
            assert_true(r1[i].retried < 4);
        /* still above the (tiny) threshold after the choice: polished further,
         * kept only when that lowered max_rel */
        if (inner)
            assert_true((r1[i].retried & 16) || r1[i].max_rel <= 1e-9);
        assert_true(!(r1[i].retried & 32) || (r1[i].retried & 16));
        extended += (r1[i].retried & 16) != 0;
        double rms, mx, edge;
        elsa_embed_length_errors(p.t, X1 + i * V3, L1 + i * E, &rms, &mx, &edge, NULL);
        assert_double_equal(mx, r1[i].max_rel, 1e-15);
        assert_double_equal(edge, r1[i].rms_rel_edge, 1e-15);
        print_message("frame %d: max_rel %.3g without, %.3g with the candidate (%s)\n", i,
                      r0[i].max_rel, r1[i].max_rel, r1[i].retried >= 8 ? "kept" : "not kept");
    }
    assert_true(extended > 0);
    assert_true(r1[1].max_rel <= r0[1].max_rel);
    assert_true(r1[n - 1].max_rel < 1e-9);
    assert_true(aligned_rms(p.t->V, X1 + (n - 1) * V3, p.B->X) < 1e-9 * diag(p.t->V, p.B->X));
    free(X0);
    free(X1);
    free(L1);
    elsa_interp_path_free(&path);
    pair_free(&p);
}

/* Vertex mode is exact linear interpolation of the aligned inputs. */
static void test_vertex_mode(void **st)
{
    (void)st;
    pair p;
    pair_synth(&p, "arm", 500, 0, 1); /* straight -> lbs */
    /* move B rigidly: vertex mode aligns it back first */
    const double R[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, tr[3] = {2.385, -1, 0.5};
    elsa_rigid_apply(p.B->V, p.B->X, R, tr);
    const int n = 5;
    const size_t V3 = 3 * (size_t)p.t->V;
    double *Xs = malloc(sizeof(double) * V3 * n), *Bal = malloc(sizeof(double) * V3);
    memcpy(Bal, p.B->X, sizeof(double) * V3);
    assert_int_equal(elsa_rigid_align(NULL, p.t->V, Bal, p.A->X, NULL), ELSA_OK);
    elsa_interp_frame r[5];
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, n, 0, 1, &path), ELSA_OK);
    const double *X[2] = {p.A->X, p.B->X};
    elsa_interp_options o = elsa_interp_options_default();
    o.mode = ELSA_INTERP_VERTEX;
    run(p.t, 2, X, &o, path, Xs, NULL, r);
    for (int i = 0; i < n; i++) {
        double t = i / 4.0;
        assert_int_equal(r[i].kind, ELSA_FRAME_VERTEX);
        for (size_t c = 0; c < V3; c++)
            assert_double_equal(Xs[i * V3 + c], (1 - t) * p.A->X[c] + t * Bal[c], 1e-12);
    }
    /* the collapsing elbow: vertex interpolation misses the targets in between */
    assert_true(r[2].max_rel > r[0].max_rel + 1e-3);
    free(Xs);
    free(Bal);
    elsa_interp_path_free(&path);
    pair_free(&p);
}

/* Squared mode: the targets are sqrt((1 - t) LA^2 + t LB^2). */
static void test_squared(void **st)
{
    (void)st;
    pair p;
    pair_synth(&p, "bend", 650, 0, 2);
    const int n = 3;
    const size_t V3 = 3 * (size_t)p.t->V, E = (size_t)p.t->E;
    double *Xs = malloc(sizeof(double) * V3 * n), *Ls = malloc(sizeof(double) * E * n);
    double *LA = malloc(sizeof(double) * E), *LB = malloc(sizeof(double) * E);
    elsa_mesh_edge_lengths(p.t, p.A->X, LA);
    elsa_mesh_edge_lengths(p.t, p.B->X, LB);
    elsa_interp_frame r[3];
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, n, 0, 1, &path), ELSA_OK);
    const double *X[2] = {p.A->X, p.B->X};
    elsa_interp_options o = elsa_interp_options_default();
    o.squared = 1;
    run(p.t, 2, X, &o, path, Xs, Ls, r);
    int differs = 0;
    for (size_t e = 0; e < E; e++) {
        double want = sqrt(0.5 * LA[e] * LA[e] + 0.5 * LB[e] * LB[e]);
        assert_double_equal(Ls[E + e], want, 1e-14 * want);
        differs += fabs(want - 0.5 * (LA[e] + LB[e])) > 1e-12;
    }
    assert_true(differs > 0);
    assert_true(r[1].max_rel < 0.05);
    double rms, mx;
    elsa_embed_length_errors(p.t, Xs + V3, Ls + E, &rms, &mx, NULL, NULL);
    assert_double_equal(mx, r[1].max_rel, 1e-15);
    free(Xs);
    free(Ls);
    free(LA);
    free(LB);
    elsa_interp_path_free(&path);
    pair_free(&p);
}

/* A grid (nx x ny squares, x in [-1, 1]) folded along x = 0 by angle a. */
static elsa_mesh *folded_grid(int nx, int ny, double a)
{
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(NULL, (nx + 1) * (ny + 1), 2 * nx * ny, &m), ELSA_OK);
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            double x = -1 + 2.0 * i / nx, y = (double)j / ny + 0.01 * i * i / (nx * nx);
            double *p = m->X + 3 * (j * (nx + 1) + i);
            if (x <= 0) {
                p[0] = x;
                p[1] = y;
                p[2] = 0;
            } else { /* rotate about the y axis */
                p[0] = x * cos(a);
                p[1] = y;
                p[2] = x * sin(a);
            }
        }
    int f = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int v = j * (nx + 1) + i;
            int32_t *q = m->faces + 6 * f++;
            q[0] = v;
            q[1] = v + 1;
            q[2] = v + nx + 2;
            q[3] = v;
            q[4] = v + nx + 2;
            q[5] = v + nx + 1;
        }
    return m;
}

/* Two meshes whose crease straddles +-pi: the in-between folds through pi
 * (circular averaging), it does not unfold through 0. */
static void test_straddling_pi(void **st)
{
    (void)st;
    elsa_mesh *A = folded_grid(6, 4, M_PI - 0.05), *B = folded_grid(6, 4, M_PI + 0.05);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, A->V, A->F, A->faces, &t), ELSA_OK);
    double *bA = malloc(sizeof(double) * (size_t)t->E), *bB = malloc(sizeof(double) * (size_t)t->E);
    elsa_mesh_bending_angles(t, A->X, bA);
    elsa_mesh_bending_angles(t, B->X, bB);
    int straddle = 0;
    for (int32_t e = 0; e < t->E; e++)
        straddle += !isnan(bA[e]) && fabs(bA[e]) > 3 && bA[e] * bB[e] < 0;
    assert_true(straddle >= 4);
    const int n = 5;
    const size_t V3 = 3 * (size_t)t->V, E = (size_t)t->E;
    double *Xs = malloc(sizeof(double) * V3 * n), *beta = malloc(sizeof(double) * E);
    elsa_interp_frame r[5];
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, n, 0, 1, &path), ELSA_OK);
    const double *X[2] = {A->X, B->X};
    for (int warm = ELSA_WARM_PREDICT; warm <= ELSA_WARM_NONE; warm++) {
        elsa_interp_options o = elsa_interp_options_default();
        o.warm = warm;
        run(t, 2, X, &o, path, Xs, NULL, r);
        elsa_mesh_bending_angles(t, Xs + 2 * V3, beta);
        int near_pi = 0;
        for (int32_t e = 0; e < t->E; e++)
            if (!isnan(bA[e]) && fabs(bA[e]) > 3)
                near_pi += fabs(beta[e]) > 3.0;
        assert_int_equal(near_pi, straddle);
        for (int i = 0; i < n; i++)
            assert_true(r[i].max_rel < 1e-6);
        /* ends: A and B */
        assert_true(aligned_rms(t->V, Xs + (n - 1) * V3, B->X) < 1e-6);
    }
    free(Xs);
    free(beta);
    free(bA);
    free(bB);
    elsa_interp_path_free(&path);
    elsa_topology_free(&t);
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
}

/* Extrapolation that breaks triangle inequalities: refused by default with
 * the frame and face named; clamped on request. */
static void test_extrapolation(void **st)
{
    (void)st;
    elsa_mesh *A = tu_icosphere(2), *B = NULL;
    assert_int_equal(elsa_mesh_copy(NULL, A, &B), ELSA_OK);
    for (int c = 0; c < 3; c++) /* vertex 0 pushed out: its spokes lengthen */
        B->X[c] *= 1.5;
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, A->V, A->F, A->faces, &t), ELSA_OK);
    /* t such that the spokes of vertex 0 shrink to 0.4 of the ring edges */
    double *LA = malloc(sizeof(double) * (size_t)t->E), *LB = malloc(sizeof(double) * (size_t)t->E);
    elsa_mesh_edge_lengths(t, A->X, LA);
    elsa_mesh_edge_lengths(t, B->X, LB);
    int32_t spoke = t->ring_edge[t->ring_start[0]];
    double tt = (0.4 * LA[spoke] - LA[spoke]) / (LB[spoke] - LA[spoke]);
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, 3, 0, tt, &path), ELSA_OK);
    const double *X[2] = {A->X, B->X};
    elsa_context *ctx = elsa_context_alloc();
    elsa_interp_options o = elsa_interp_options_default();
    elsa_interp *s = NULL;
    assert_int_equal(elsa_interp_alloc(ctx, t, 2, X, &o, &s), ELSA_OK);
    assert_int_equal(elsa_interp_start(ctx, s, path), ELSA_OK);
    double *Xf = malloc(sizeof(double) * 3 * (size_t)t->V);
    elsa_interp_frame r;
    assert_int_equal(elsa_interp_next(ctx, s, Xf, NULL, &r), ELSA_OK);
    assert_int_equal(elsa_interp_next(ctx, s, Xf, NULL, &r), ELSA_OK); /* half-way: fine */
    assert_int_equal(elsa_interp_next(ctx, s, Xf, NULL, &r), ELSA_EINPUT);
    print_message("refused: %s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), "frame 2: face "));
    assert_non_null(strstr(elsa_context_message(ctx), "triangle inequality"));
    assert_true(r.bad_faces >= 5);
    assert_non_null(strstr(r.warning, "face "));
    /* checked in advance: refused before any frame, named */
    assert_int_equal(elsa_interp_check_path(ctx, s, path), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "frame 2: face "));
    elsa_interp_free(&s);
    /* clamped: the totals count the clamped frames and sum the measures */
    o.clamp = 1;
    assert_int_equal(elsa_interp_alloc(ctx, t, 2, X, &o, &s), ELSA_OK);
    assert_int_equal(elsa_interp_check_path(ctx, s, path), ELSA_OK);
    assert_int_equal(elsa_interp_start(ctx, s, path), ELSA_OK);
    const elsa_interp_totals *T = elsa_interp_sequence_totals(s);
    assert_int_equal(T->clamped_frames, 1);
    assert_int_equal(T->first_clamped, 2);
    assert_true(T->clamped_faces >= 5);
    assert_non_null(strstr(T->first_warning, "face "));
    assert_int_equal(T->frames, 0);
    assert_int_equal(elsa_interp_withhold(ctx, s), ELSA_EUSAGE); /* nothing made yet */
    double max_rel = 0, seconds = 0;
    elsa_interp_totals before;
    for (int i = 0; i < 3; i++) {
        before = *T;
        int rc = elsa_interp_next(ctx, s, Xf, NULL, &r);
        if (rc)
            print_message("%s\n", elsa_context_message(ctx));
        assert_int_equal(rc, ELSA_OK);
        max_rel = fmax(max_rel, r.max_rel);
        seconds += r.seconds;
    }
    assert_int_equal(T->frames, 3);
    assert_int_equal(T->failed, 0);
    assert_double_equal(T->max_rel, max_rel, 0);
    assert_double_equal(T->seconds, seconds, 1e-12);
    assert_true(T->max_rel_frame >= 0 && T->max_rel_frame < 3);
    assert_true(T->volume_min <= T->volume_max);
    /* the last frame withheld: its measures leave, it counts as failed */
    assert_int_equal(elsa_interp_withhold(ctx, s), ELSA_OK);
    assert_int_equal(T->failed, 1);
    assert_int_equal(T->frames, 3);
    assert_double_equal(T->max_rel, before.max_rel, 0);
    assert_double_equal(T->seconds, before.seconds, 0);
    assert_int_equal(elsa_interp_withhold(ctx, s), ELSA_EUSAGE); /* once */
    print_message("clamped: %d bad faces, %d clamped, max_rel %.3g; warning: %s\n", r.bad_faces,
                  r.clamped_faces, r.max_rel, r.warning);
    assert_true(r.clamped_faces >= 5);
    assert_non_null(strstr(r.warning, "face "));
    for (int32_t i = 0; i < 3 * t->V; i++)
        assert_true(isfinite(Xf[i]));
    free(Xf);
    free(LA);
    free(LB);
    elsa_interp_free(&s);
    elsa_interp_path_free(&path);
    elsa_context_free(&ctx);
    elsa_topology_free(&t);
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
}

/* Bilinear on four meshes and the spline on three: sequences run, every
 * frame within the targets; through-points of the spline are frames. */
static void test_loops_embed(void **st)
{
    (void)st;
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    so.vertices = 650;
    so.steps = 4;
    so.angle = 60;
    elsa_synth_set *set = NULL;
    assert_int_equal(elsa_synth_bend(NULL, &so, &set), ELSA_OK);
    elsa_mesh *M[4] = {NULL};
    for (int k = 0; k < 4; k++)
        assert_int_equal(elsa_synth_set_mesh(NULL, set, k, &M[k]), ELSA_OK);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, M[0]->V, M[0]->F, M[0]->faces, &t), ELSA_OK);
    const double *X[4] = {M[0]->X, M[1]->X, M[2]->X, M[3]->X};
    const size_t V3 = 3 * (size_t)t->V;
    double *Xs = malloc(sizeof(double) * V3 * 8);
    elsa_interp_frame r[8];
    elsa_interp_path *path = NULL;
    elsa_interp_options o = elsa_interp_options_default();
    assert_int_equal(elsa_interp_path_bilinear(NULL, 8, 0.5, 0.5, 0.5, 0, &path), ELSA_OK);
    run(t, 4, X, &o, path, Xs, NULL, r);
    for (int i = 0; i < 8; i++)
        assert_true(r[i].max_rel < 0.05 && r[i].rms_rel < 0.005);
    elsa_interp_path_free(&path);
    const double P[9] = {1, 0, 0, 0, 1, 0, 0.2, 0.2, 0.6};
    assert_int_equal(elsa_interp_path_spline(NULL, 6, 3, P, &path), ELSA_OK);
    run(t, 3, X, &o, path, Xs, NULL, r);
    /* frames 0 and 2 are inputs 0 and 1 exactly */
    assert_true(aligned_rms(t->V, Xs, M[0]->X) < 1e-7);
    assert_true(aligned_rms(t->V, Xs + 2 * V3, M[1]->X) < 1e-7);
    for (int i = 0; i < 6; i++)
        assert_true(r[i].max_rel < 0.05 && r[i].rms_rel < 0.005);
    elsa_interp_path_free(&path);
    /* a path for the wrong number of inputs */
    assert_int_equal(elsa_interp_path_linear(NULL, 3, 0, 1, &path), ELSA_OK);
    elsa_interp *s = NULL;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_interp_alloc(ctx, t, 3, X, &o, &s), ELSA_OK);
    assert_int_equal(elsa_interp_start(ctx, s, path), ELSA_EUSAGE);
    assert_int_equal(elsa_interp_next(ctx, s, Xs, NULL, NULL), ELSA_EUSAGE);
    elsa_interp_free(&s);
    o.keyframe_every = 0;
    assert_int_equal(elsa_interp_alloc(ctx, t, 3, X, &o, &s), ELSA_EUSAGE);
    elsa_context_free(&ctx);
    elsa_interp_path_free(&path);
    free(Xs);
    for (int k = 0; k < 4; k++)
        elsa_mesh_free(&M[k]);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
}

/* Allocation failures on every allocation of set-up and one frame leave no
 * leak and report ELSA_ENOMEM. */
static void test_fault_injection(void **st)
{
    (void)st;
    elsa_mesh *A = tu_icosphere(1), *B = NULL;
    assert_int_equal(elsa_mesh_copy(NULL, A, &B), ELSA_OK);
    tu_jitter(B, 0.02, 7);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, A->V, A->F, A->faces, &t), ELSA_OK);
    const double *X[2] = {A->X, B->X};
    elsa_interp_path *path = NULL;
    assert_int_equal(elsa_interp_path_linear(NULL, 3, 0, 1, &path), ELSA_OK);
    double *Xf = malloc(sizeof(double) * 3 * (size_t)t->V);
    elsa_context *ctx = elsa_context_alloc();
    elsa_interp_options o = elsa_interp_options_default();
    o.keyframe_every = 2;
    int failures = 0;
    for (long k = 1; k < 400; k++) {
        elsa_context_fail_allocation(ctx, k, 0);
        elsa_interp *s = NULL;
        int rc = elsa_interp_alloc(ctx, t, 2, X, &o, &s);
        if (!rc)
            rc = elsa_interp_start(ctx, s, path);
        for (int i = 0; !rc && i < 3; i++)
            rc = elsa_interp_next(ctx, s, Xf, NULL, NULL);
        elsa_interp_free(&s);
        long used = elsa_context_fail_allocation(ctx, 0, 0);
        if (rc == ELSA_OK && used < k)
            break;
        assert_true(rc == ELSA_ENOMEM || rc == ELSA_ENUMERIC);
        failures++;
        elsa_context_clear(ctx);
    }
    assert_true(failures > 10);
    free(Xf);
    elsa_context_free(&ctx);
    elsa_interp_path_free(&path);
    elsa_topology_free(&t);
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_path),     cmocka_unit_test(test_bilinear),
        cmocka_unit_test(test_spline),          cmocka_unit_test(test_csv),
        cmocka_unit_test(test_clamp),           cmocka_unit_test(test_ends_at_inputs),
        cmocka_unit_test(test_warm_and_key_agree), cmocka_unit_test(test_vertex_candidate),
        cmocka_unit_test(test_vertex_mode),
        cmocka_unit_test(test_squared),         cmocka_unit_test(test_straddling_pi),
        cmocka_unit_test(test_extrapolation),   cmocka_unit_test(test_loops_embed),
        cmocka_unit_test(test_fault_injection),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
