/* elsa embed: frames, then positions, by two sparse least-squares solves. */
#include "embed/reconstruct.h"

#include <math.h>
#include <string.h>

#include "linalg/spd.h"
#include "mesh/geometry.h"
#include "mesh/rigid.h"

struct elsa_embed_reconstructor {
    const elsa_topology *t;
    elsa_spd *dual;        /* F x F dual-graph Laplacian (preconditioner), factored */
    elsa_spd *positions;   /* V x V graph Laplacian, factored */
    elsa_spd *frames;      /* 3F x 3F frame system, analysed at its first use */
    uint8_t *face_fixed;   /* F: the face fixed to I in its component */
    uint8_t *vertex_fixed; /* V: the vertex fixed at the origin */
    int32_t *order;        /* F: faces in breadth-first order from the fixed faces */
    int32_t *parent_edge;  /* F: edge to the BFS parent (-1 for fixed faces) */
    double *psi;           /* F x 3 side directions in each face's layout */
    double *G;             /* F x 9 frames */
    double *T;             /* F x 9 tree-propagated frames (the gauge) */
    double *M;             /* E x 9 transition rotations */
    double *D;             /* E x 9 gauge-transformed transitions T1 M T2^T */
    double *cg;            /* 5 x 9F conjugate-gradient vectors */
    double *rhs, *sol;     /* V x 3 position work */
};

void elsa_embed_reconstructor_free(elsa_embed_reconstructor **r)
{
    if (!r || !*r)
        return;
    elsa_embed_reconstructor *p = *r;
    elsa_spd_free(&p->dual);
    elsa_spd_free(&p->positions);
    elsa_spd_free(&p->frames);
    elsa_free(p->face_fixed);
    elsa_free(p->vertex_fixed);
    elsa_free(p->order);
    elsa_free(p->parent_edge);
    elsa_free(p->psi);
    elsa_free(p->G);
    elsa_free(p->T);
    elsa_free(p->M);
    elsa_free(p->D);
    elsa_free(p->cg);
    elsa_free(p->rhs);
    elsa_free(p->sol);
    elsa_free(p);
    *r = NULL;
}

static int side_of(const elsa_topology *t, int32_t f, int32_t e)
{
    const int32_t *fe = t->face_edges + 3 * f;
    return fe[0] == e ? 0 : fe[1] == e ? 1 : 2;
}

/* One face and one vertex fixed per connected component, and the faces in
 * breadth-first order over interior edges from the fixed ones. */
static void choose_anchors(elsa_embed_reconstructor *r)
{
    const elsa_topology *t = r->t;
    int32_t head = 0, tail = 0;
    for (int32_t f = 0; f < t->F; f++)
        r->parent_edge[f] = -2; /* unvisited */
    for (int32_t f0 = 0; f0 < t->F; f0++) {
        if (r->parent_edge[f0] != -2)
            continue;
        r->face_fixed[f0] = 1;
        r->vertex_fixed[t->faces[3 * f0]] = 1;
        r->parent_edge[f0] = -1;
        r->order[tail++] = f0;
        while (head < tail) {
            int32_t f = r->order[head++];
            for (int k = 0; k < 3; k++) {
                int32_t e = t->face_edges[3 * f + k];
                if (!elsa_topology_edge_interior(t, e))
                    continue;
                int32_t g = t->edge_faces[2 * e] == f ? t->edge_faces[2 * e + 1] : t->edge_faces[2 * e];
                if (r->parent_edge[g] != -2)
                    continue;
                r->parent_edge[g] = e;
                r->order[tail++] = g;
            }
        }
    }
}

/* The dual-graph Laplacian (faces joined by interior edges), Dirichlet at
 * the fixed faces: topology only, so factored once here.  It preconditions
 * the frame system, which it equals when the frames are consistent. */
static int build_dual_system(elsa_context *ctx, elsa_embed_reconstructor *r)
{
    const elsa_topology *t = r->t;
    int32_t *pairs = elsa_malloc(ctx, (size_t)t->E * 2 + 2, sizeof *pairs);
    if (!pairs)
        return ELSA_ENOMEM;
    int64_t n = 0;
    for (int32_t e = 0; e < t->E; e++)
        if (elsa_topology_edge_interior(t, e)) {
            pairs[2 * n] = t->edge_faces[2 * e];
            pairs[2 * n + 1] = t->edge_faces[2 * e + 1];
            n++;
        }
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, t->F, n, pairs, &cp, &ri);
    elsa_free(pairs);
    if (!rc)
        /* factored once per topology, solved a few dozen times per embedding:
         * AMD's analysis is several times cheaper than METIS's and the
         * solves are no slower */
        rc = elsa_spd_alloc_ordered(ctx, t->F, 1, cp, ri, ELSA_SPD_ORDER_AMD, &r->dual);
    elsa_free(cp);
    elsa_free(ri);
    if (rc)
        return rc;
    double *A = elsa_spd_values(r->dual);
    memset(A, 0, sizeof(double) * (size_t)elsa_spd_nnz(r->dual));
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        if (!r->face_fixed[f1])
            A[elsa_spd_slot(r->dual, f1, f1)] += 1;
        if (!r->face_fixed[f2])
            A[elsa_spd_slot(r->dual, f2, f2)] += 1;
        if (!r->face_fixed[f1] && !r->face_fixed[f2])
            A[elsa_spd_slot(r->dual, f1, f2)] -= 1;
    }
    for (int32_t f = 0; f < t->F; f++) {
        int64_t d = elsa_spd_slot(r->dual, f, f);
        if (r->face_fixed[f] || A[d] == 0) /* isolated faces are fixed anyway */
            A[d] = 1.0;
    }
    return elsa_spd_factor(ctx, r->dual, 0.0);
}

/* The position Laplacian: topology only, so it is factored once here. */
static int build_position_system(elsa_context *ctx, elsa_embed_reconstructor *r)
{
    const elsa_topology *t = r->t;
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, t->V, t->E, t->edges, &cp, &ri);
    if (!rc)
        rc = elsa_spd_alloc_ordered(ctx, t->V, 1, cp, ri, ELSA_SPD_ORDER_AMD,
                                    &r->positions); /* as the dual system */
    elsa_free(cp);
    elsa_free(ri);
    if (rc)
        return rc;
    double *A = elsa_spd_values(r->positions);
    memset(A, 0, sizeof(double) * (size_t)elsa_spd_nnz(r->positions));
    for (int32_t e = 0; e < t->E; e++) {
        int32_t a = t->edges[2 * e], b = t->edges[2 * e + 1];
        double w = (t->edge_faces[2 * e] >= 0) + (t->edge_faces[2 * e + 1] >= 0);
        if (!r->vertex_fixed[a])
            A[elsa_spd_slot(r->positions, a, a)] += w;
        if (!r->vertex_fixed[b])
            A[elsa_spd_slot(r->positions, b, b)] += w;
        if (!r->vertex_fixed[a] && !r->vertex_fixed[b])
            A[elsa_spd_slot(r->positions, a, b)] -= w;
    }
    for (int32_t v = 0; v < t->V; v++)
        if (r->vertex_fixed[v])
            A[elsa_spd_slot(r->positions, v, v)] = 1.0;
    return elsa_spd_factor(ctx, r->positions, 0.0);
}

int elsa_embed_reconstructor_alloc(elsa_context *ctx, const elsa_topology *t,
                                   elsa_embed_reconstructor **out)
{
    elsa_embed_reconstructor *r = elsa_malloc(ctx, 1, sizeof *r);
    if (!r)
        return ELSA_ENOMEM;
    r->t = t;
    r->face_fixed = elsa_malloc(ctx, (size_t)t->F, 1);
    r->vertex_fixed = elsa_malloc(ctx, (size_t)t->V, 1);
    r->order = elsa_malloc(ctx, (size_t)t->F, sizeof(int32_t));
    r->parent_edge = elsa_malloc(ctx, (size_t)t->F, sizeof(int32_t));
    r->psi = elsa_malloc(ctx, (size_t)t->F * 3, sizeof(double));
    r->G = elsa_malloc(ctx, (size_t)t->F * 9, sizeof(double));
    r->T = elsa_malloc(ctx, (size_t)t->F * 9, sizeof(double));
    r->M = elsa_malloc(ctx, (size_t)t->E * 9, sizeof(double));
    r->D = elsa_malloc(ctx, (size_t)t->E * 9, sizeof(double));
    r->cg = elsa_malloc(ctx, (size_t)t->F * 9 * 5, sizeof(double));
    r->rhs = elsa_malloc(ctx, (size_t)t->V * 3, sizeof(double));
    r->sol = elsa_malloc(ctx, (size_t)t->V * 3, sizeof(double));
    int rc = (!r->face_fixed || !r->vertex_fixed || !r->order || !r->parent_edge || !r->psi ||
              !r->G || !r->T || !r->M || !r->D || !r->cg || !r->rhs || !r->sol)
                 ? ELSA_ENOMEM : ELSA_OK;
    if (!rc) {
        choose_anchors(r);
        rc = build_dual_system(ctx, r);
    }
    if (!rc)
        rc = build_position_system(ctx, r);
    if (rc) {
        elsa_embed_reconstructor_free(&r);
        return rc;
    }
    *out = r;
    return ELSA_OK;
}

/* Side directions of every face's planar layout. */
static void layouts(elsa_embed_reconstructor *r, const double *L)
{
    const elsa_topology *t = r->t;
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *fe = t->face_edges + 3 * f;
        double l0 = L[fe[0]], l1 = L[fe[1]], l2 = L[fe[2]];
        double th0 = elsa_corner_angle(l1, l2, l0), th1 = elsa_corner_angle(l2, l0, l1);
        r->psi[3 * f] = 0.0;
        r->psi[3 * f + 1] = M_PI - th1;
        r->psi[3 * f + 2] = M_PI + th0;
    }
}

/* M = Rz(p1) Rx(b) Rz(-p2), row-major. */
static void transition(double p1, double b, double p2, double *M)
{
    double c1 = cos(p1), s1 = sin(p1), cb = cos(b), sb = sin(b), c2 = cos(p2), s2 = sin(p2);
    double A[9] = {c1, -s1 * cb, s1 * sb, s1, c1 * cb, -c1 * sb, 0, sb, cb}; /* Rz(p1) Rx(b) */
    double Bm[9] = {c2, s2, 0, -s2, c2, 0, 0, 0, 1};                          /* Rz(-p2) */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            M[3 * i + j] = A[3 * i] * Bm[j] + A[3 * i + 1] * Bm[3 + j] + A[3 * i + 2] * Bm[6 + j];
}

/* C = A B, or A B^T with bt = 1 (3 x 3 row-major). */
static void mul3(const double *A, const double *B, int bt, double *C)
{
    double R[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += A[3 * i + k] * (bt ? B[3 * j + k] : B[3 * k + j]);
            R[3 * i + j] = s;
        }
    memcpy(C, R, sizeof R);
}

/* y = A x for the gauge-transformed frame system: x holds 3 rows r of 3F
 * entries (face f, component c at r * 3F + 3f + c); fixed faces are held. */
static void frame_apply(const elsa_embed_reconstructor *r, const double *x, double *y)
{
    const elsa_topology *t = r->t;
    const int64_t n = 3 * (int64_t)t->F;
    memset(y, 0, sizeof(double) * 3 * (size_t)n);
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        const double *D = r->D + 9 * e;
        for (int rr = 0; rr < 3; rr++) {
            const double *x1 = x + rr * n + 3 * f1, *x2 = x + rr * n + 3 * f2;
            double *y1 = y + rr * n + 3 * f1, *y2 = y + rr * n + 3 * f2;
            /* residual y2 - D^T y1: blocks (f1,f1) I, (f2,f2) I, (f1,f2) -D, (f2,f1) -D^T */
            for (int c = 0; c < 3; c++) {
                y1[c] += x1[c] - (D[3 * c] * x2[0] + D[3 * c + 1] * x2[1] + D[3 * c + 2] * x2[2]);
                y2[c] += x2[c] - (D[c] * x1[0] + D[3 + c] * x1[1] + D[6 + c] * x1[2]);
            }
        }
    }
    for (int32_t f = 0; f < t->F; f++)
        if (r->face_fixed[f])
            for (int rr = 0; rr < 3; rr++)
                for (int c = 0; c < 3; c++)
                    y[rr * n + 3 * f + c] = 0;
}

/* z = P^-1 y with P = dual Laplacian on every (row, component) slice. */
static int frame_precondition(elsa_context *ctx, elsa_embed_reconstructor *r, const double *y,
                              double *z)
{
    const int32_t F = r->t->F;
    const int64_t n = 3 * (int64_t)F;
    double *slice = r->cg + 4 * 3 * n; /* 9F scratch */
    for (int rr = 0; rr < 3; rr++)
        for (int c = 0; c < 3; c++)
            for (int32_t f = 0; f < F; f++)
                slice[(3 * rr + c) * (int64_t)F + f] = r->face_fixed[f] ? 0 : y[rr * n + 3 * f + c];
    int rc = elsa_spd_solve(ctx, r->dual, 9, slice, slice);
    if (rc)
        return rc;
    for (int rr = 0; rr < 3; rr++)
        for (int c = 0; c < 3; c++)
            for (int32_t f = 0; f < F; f++)
                z[rr * n + 3 * f + c] = r->face_fixed[f] ? 0 : slice[(3 * rr + c) * (int64_t)F + f];
    return ELSA_OK;
}

static double dot(const double *a, const double *b, int64_t n)
{
    double s = 0;
    for (int64_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* Conjugate-gradient iterations before the frame system is solved directly:
 * closing angles need a few, angles far from closing hundreds. */
#define FRAME_CG_ITERATIONS 25

/* The frame system's pattern: 3 x 3 blocks of faces joined by an interior
 * edge (one row of the frames at a time: the rows share the matrix). */
static int frame_system_alloc(elsa_context *ctx, elsa_embed_reconstructor *r)
{
    const elsa_topology *t = r->t;
    int32_t *pairs = elsa_malloc(ctx, (size_t)t->E * 18 + 2, sizeof *pairs);
    if (!pairs)
        return ELSA_ENOMEM;
    int64_t n = 0;
    for (int32_t e = 0; e < t->E; e++)
        if (elsa_topology_edge_interior(t, e))
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) {
                    pairs[2 * n] = 3 * t->edge_faces[2 * e] + i;
                    pairs[2 * n + 1] = 3 * t->edge_faces[2 * e + 1] + j;
                    n++;
                }
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, 3 * t->F, n, pairs, &cp, &ri);
    elsa_free(pairs);
    if (!rc)
        rc = elsa_spd_alloc_blocked(ctx, 3 * t->F, 3, cp, ri, &r->frames);
    elsa_free(cp);
    elsa_free(ri);
    return rc;
}

/* The frame system A d = -A y0 of solve_frames by a Cholesky factorization,
 * into x (3 rows of 3F): for angles far from closing, where conjugate
 * gradients crawl. */
static int frames_direct(elsa_context *ctx, elsa_embed_reconstructor *r, const double *b, double *x)
{
    const elsa_topology *t = r->t;
    int rc = r->frames ? ELSA_OK : frame_system_alloc(ctx, r);
    if (rc)
        return rc;
    double *A = elsa_spd_values(r->frames);
    memset(A, 0, sizeof(double) * (size_t)elsa_spd_nnz(r->frames));
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        const double *D = r->D + 9 * e;
        for (int c = 0; c < 3; c++) {
            if (!r->face_fixed[f1])
                A[elsa_spd_slot(r->frames, 3 * f1 + c, 3 * f1 + c)] += 1;
            if (!r->face_fixed[f2])
                A[elsa_spd_slot(r->frames, 3 * f2 + c, 3 * f2 + c)] += 1;
            if (r->face_fixed[f1] || r->face_fixed[f2])
                continue;
            for (int k = 0; k < 3; k++)
                A[elsa_spd_slot(r->frames, 3 * f1 + c, 3 * f2 + k)] -= D[3 * c + k];
        }
    }
    for (int32_t f = 0; f < t->F; f++)
        for (int c = 0; c < 3; c++) {
            int64_t d = elsa_spd_slot(r->frames, 3 * f + c, 3 * f + c);
            if (r->face_fixed[f] || A[d] == 0)
                A[d] = 1.0;
        }
    rc = elsa_spd_factor(ctx, r->frames, 0.0);
    if (!rc)
        rc = elsa_spd_solve(ctx, r->frames, 3, b, x);
    return rc;
}

/* Frames by least squares: tree-propagated frames T fix the gauge, then
 * preconditioned conjugate gradients on H (G = H T) from H = I. */
static int solve_frames(elsa_context *ctx, elsa_embed_reconstructor *r, const double *beta,
                        elsa_embed_reconstruct_report *rep)
{
    const elsa_topology *t = r->t;
    const int64_t n = 3 * (int64_t)t->F, N = 3 * n;
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        double p1 = r->psi[3 * f1 + side_of(t, f1, e)];
        double p2 = r->psi[3 * f2 + side_of(t, f2, e)] + M_PI;
        transition(p1, beta[e], p2, r->M + 9 * e); /* R_f2 = R_f1 M */
    }
    static const double ident[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int32_t i = 0; i < t->F; i++) {
        int32_t f = r->order[i], e = r->parent_edge[f];
        if (e < 0) {
            memcpy(r->T + 9 * f, ident, sizeof ident);
            continue;
        }
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        if (f == f2)
            mul3(r->T + 9 * f1, r->M + 9 * e, 0, r->T + 9 * f);
        else
            mul3(r->T + 9 * f2, r->M + 9 * e, 1, r->T + 9 * f);
    }
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        double TM[9];
        mul3(r->T + 9 * t->edge_faces[2 * e], r->M + 9 * e, 0, TM);
        mul3(TM, r->T + 9 * t->edge_faces[2 * e + 1], 1, r->D + 9 * e); /* T1 M T2^T */
    }
    /* PCG on the increment d of y (rows of H): A d = -A y0, y0 = I. */
    double *x = r->cg, *res = r->cg + N, *z = r->cg + 2 * N, *p = r->cg + 3 * N;
    double *q = r->G; /* F x 9 = N doubles: scratch until the frames are formed */
    for (int rr = 0; rr < 3; rr++)
        for (int32_t f = 0; f < t->F; f++)
            for (int c = 0; c < 3; c++)
                p[rr * n + 3 * f + c] = rr == c;
    frame_apply(r, p, res);
    for (int64_t i = 0; i < N; i++) {
        res[i] = -res[i];
        x[i] = 0;
    }
    double r0 = sqrt(dot(res, res, N)), rnorm = r0;
    int rc = frame_precondition(ctx, r, res, z), it = 0;
    memcpy(p, z, sizeof(double) * (size_t)N);
    double rz = dot(res, z, N);
    const double tol = 1e-13 * sqrt((double)t->F);
    while (!rc && rnorm > tol && it < FRAME_CG_ITERATIONS) {
        frame_apply(r, p, q);
        double pq = dot(p, q, N);
        if (!(pq > 0))
            break;
        double alpha = rz / pq;
        for (int64_t i = 0; i < N; i++) {
            x[i] += alpha * p[i];
            res[i] -= alpha * q[i];
        }
        rnorm = sqrt(dot(res, res, N));
        rc = frame_precondition(ctx, r, res, z);
        double rz1 = dot(res, z, N);
        for (int64_t i = 0; i < N; i++)
            p[i] = z[i] + (rz1 / rz) * p[i];
        rz = rz1;
        it++;
    }
    if (!rc && rnorm > tol) {
        /* angles far from closing: the preconditioner no longer resembles
         * the system, so solve it directly (the right-hand side again) */
        for (int rr = 0; rr < 3; rr++)
            for (int32_t f = 0; f < t->F; f++)
                for (int c = 0; c < 3; c++)
                    p[rr * n + 3 * f + c] = rr == c;
        frame_apply(r, p, res);
        for (int64_t i = 0; i < N; i++)
            res[i] = -res[i];
        rc = frames_direct(ctx, r, res, x);
        rep->frame_direct = 1;
    }
    if (rc)
        return elsa_error_prefix(ctx, "frame solve: ");
    rep->frame_iterations = it;
    /* G_f = H_f T_f with H_f[rr][c] = delta + x */
    for (int32_t f = 0; f < t->F; f++) {
        double H[9];
        for (int rr = 0; rr < 3; rr++)
            for (int c = 0; c < 3; c++)
                H[3 * rr + c] = (rr == c) + x[rr * n + 3 * f + c];
        mul3(H, r->T + 9 * f, 0, r->G + 9 * f);
    }
    double res2 = 0;
    int32_t nint = 0;
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        double GM[9];
        mul3(r->G + 9 * t->edge_faces[2 * e], r->M + 9 * e, 0, GM);
        const double *G2 = r->G + 9 * t->edge_faces[2 * e + 1];
        for (int k = 0; k < 9; k++)
            res2 += (G2[k] - GM[k]) * (G2[k] - GM[k]);
        nint++;
    }
    rep->frame_residual = nint ? sqrt(res2 / nint) : 0;
    double worst = 0;
    for (int32_t f = 0; f < t->F; f++) {
        double R[9];
        if (elsa_nearest_rotation(ctx, r->G + 9 * f, R))
            return elsa_error(ctx, ELSA_ENUMERIC, "frame of face %d degenerates (least-squares "
                              "frame is singular)", f);
        double d = 0;
        for (int k = 0; k < 9; k++)
            d += (R[k] - r->G[9 * f + k]) * (R[k] - r->G[9 * f + k]);
        worst = fmax(worst, sqrt(d));
        memcpy(r->G + 9 * f, R, sizeof R);
    }
    rep->frame_orthogonality = worst;
    return ELSA_OK;
}

static void side_vector(const elsa_embed_reconstructor *r, const double *L, int32_t f, int k,
                        double *c)
{
    double l = L[r->t->face_edges[3 * f + k]], p = r->psi[3 * f + k];
    double d0 = l * cos(p), d1 = l * sin(p);
    const double *R = r->G + 9 * f;
    for (int i = 0; i < 3; i++)
        c[i] = R[3 * i] * d0 + R[3 * i + 1] * d1;
}

static int solve_positions(elsa_context *ctx, elsa_embed_reconstructor *r, const double *L,
                           double *X, elsa_embed_reconstruct_report *rep)
{
    const elsa_topology *t = r->t;
    const int32_t V = t->V;
    double *B = r->rhs;
    memset(B, 0, sizeof(double) * (size_t)V * 3);
    for (int32_t f = 0; f < t->F; f++)
        for (int k = 0; k < 3; k++) {
            int32_t a = t->faces[3 * f + k], b = t->faces[3 * f + (k + 1) % 3];
            double c[3];
            side_vector(r, L, f, k, c);
            for (int d = 0; d < 3; d++) {
                if (!r->vertex_fixed[b])
                    B[b + (size_t)d * V] += c[d];
                if (!r->vertex_fixed[a])
                    B[a + (size_t)d * V] -= c[d];
            }
        }
    int rc = elsa_spd_solve(ctx, r->positions, 3, B, r->sol);
    if (rc)
        return elsa_error_prefix(ctx, "position solve: ");
    for (int32_t v = 0; v < V; v++)
        for (int d = 0; d < 3; d++)
            X[3 * v + d] = r->sol[v + (size_t)d * V];
    double res = 0;
    for (int32_t f = 0; f < t->F; f++)
        for (int k = 0; k < 3; k++) {
            int32_t a = t->faces[3 * f + k], b = t->faces[3 * f + (k + 1) % 3];
            double c[3];
            side_vector(r, L, f, k, c);
            for (int d = 0; d < 3; d++) {
                double v = X[3 * b + d] - X[3 * a + d] - c[d];
                res += v * v;
            }
        }
    rep->position_residual = sqrt(res / (3.0 * t->F));
    return ELSA_OK;
}

int elsa_embed_reconstruct(elsa_context *ctx, elsa_embed_reconstructor *r, const double *L,
                           const double *beta, double *X, elsa_embed_reconstruct_report *report)
{
    elsa_embed_reconstruct_report rep = {0};
    double t0 = elsa_now();
    layouts(r, L);
    int rc = solve_frames(ctx, r, beta, &rep);
    double t1 = elsa_now();
    rep.seconds_frames = t1 - t0;
    if (!rc)
        rc = solve_positions(ctx, r, L, X, &rep);
    rep.seconds_positions = elsa_now() - t1;
    for (int32_t i = 0; !rc && i < 3 * r->t->V; i++)
        if (!isfinite(X[i]))
            rc = elsa_error(ctx, ELSA_ENUMERIC, "reconstruction produced a non-finite position "
                            "(vertex %d)", i / 3);
    if (report)
        *report = rep;
    return rc;
}
