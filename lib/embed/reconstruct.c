/* elsa embed: frames, then positions, by two sparse least-squares solves. */
#include "embed/reconstruct.h"

#include <math.h>
#include <string.h>

#include "linalg/spd.h"
#include "mesh/geometry.h"
#include "mesh/rigid.h"

struct elsa_reconstructor {
    const elsa_topology *t;
    elsa_spd *frames;      /* 3F x 3F connection Laplacian */
    elsa_spd *positions;   /* V x V graph Laplacian, factored */
    uint8_t *face_fixed;   /* F: the face fixed to I in its component */
    uint8_t *vertex_fixed; /* V: the vertex fixed at the origin */
    int64_t *edge_slot;    /* E x 9: value index of block (f1, f2) entries, -1 boundary */
    int64_t *fdiag;        /* 3F: diagonal value indices of the frame matrix */
    double *psi;           /* F x 3 side directions in each face's layout */
    double *rhs, *sol;     /* 3F x 3 and V x 3 work */
    double *G;             /* F x 9 frames */
    double *M;             /* E x 9 transition rotations */
};

void elsa_reconstructor_free(elsa_reconstructor **r)
{
    if (!r || !*r)
        return;
    elsa_reconstructor *p = *r;
    elsa_spd_free(&p->frames);
    elsa_spd_free(&p->positions);
    elsa_free(p->face_fixed);
    elsa_free(p->vertex_fixed);
    elsa_free(p->edge_slot);
    elsa_free(p->fdiag);
    elsa_free(p->psi);
    elsa_free(p->rhs);
    elsa_free(p->sol);
    elsa_free(p->G);
    elsa_free(p->M);
    elsa_free(p);
    *r = NULL;
}

static int side_of(const elsa_topology *t, int32_t f, int32_t e)
{
    const int32_t *fe = t->face_edges + 3 * f;
    return fe[0] == e ? 0 : fe[1] == e ? 1 : 2;
}

/* One face and one vertex fixed per connected component. */
static void choose_anchors(elsa_reconstructor *r)
{
    const elsa_topology *t = r->t;
    for (int32_t f = 0; f < t->F; f++) {
        int32_t v = t->faces[3 * f], c = t->vertex_component[v], seen = 0;
        for (int32_t g = 0; g < f && !seen; g++)
            seen = r->face_fixed[g] && t->vertex_component[t->faces[3 * g]] == c;
        if (!seen) {
            r->face_fixed[f] = 1;
            r->vertex_fixed[v] = 1;
        }
    }
}

static int build_frame_pattern(elsa_context *ctx, elsa_reconstructor *r)
{
    const elsa_topology *t = r->t;
    const int32_t n = 3 * t->F;
    int64_t npairs = 0;
    for (int32_t e = 0; e < t->E; e++)
        npairs += elsa_topology_edge_interior(t, e) ? 9 : 0;
    int32_t *pairs = elsa_malloc(ctx, (size_t)npairs * 2 + 2, sizeof *pairs);
    if (!pairs)
        return ELSA_ENOMEM;
    int64_t p = 0;
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                pairs[2 * p] = 3 * f1 + a;
                pairs[2 * p + 1] = 3 * f2 + b;
                p++;
            }
    }
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, n, npairs, pairs, &cp, &ri);
    elsa_free(pairs);
    if (!rc)
        rc = elsa_spd_alloc(ctx, n, cp, ri, &r->frames);
    elsa_free(cp);
    elsa_free(ri);
    if (rc)
        return rc;
    r->edge_slot = elsa_malloc(ctx, (size_t)t->E * 9, sizeof(int64_t));
    r->fdiag = elsa_malloc(ctx, (size_t)n, sizeof(int64_t));
    if (!r->edge_slot || !r->fdiag)
        return ELSA_ENOMEM;
    for (int32_t e = 0; e < t->E; e++) {
        int interior = elsa_topology_edge_interior(t, e);
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                r->edge_slot[9 * e + 3 * a + b] =
                    interior ? elsa_spd_slot(r->frames, 3 * f1 + a, 3 * f2 + b) : -1;
    }
    for (int32_t i = 0; i < n; i++)
        r->fdiag[i] = elsa_spd_slot(r->frames, i, i);
    return ELSA_OK;
}

/* The position Laplacian: topology only, so it is factored once here. */
static int build_position_system(elsa_context *ctx, elsa_reconstructor *r)
{
    const elsa_topology *t = r->t;
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, t->V, t->E, t->edges, &cp, &ri);
    if (!rc)
        rc = elsa_spd_alloc(ctx, t->V, cp, ri, &r->positions);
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

int elsa_reconstructor_alloc(elsa_context *ctx, const elsa_topology *t, elsa_reconstructor **out)
{
    elsa_reconstructor *r = elsa_malloc(ctx, 1, sizeof *r);
    if (!r)
        return ELSA_ENOMEM;
    r->t = t;
    r->face_fixed = elsa_malloc(ctx, (size_t)t->F, 1);
    r->vertex_fixed = elsa_malloc(ctx, (size_t)t->V, 1);
    r->psi = elsa_malloc(ctx, (size_t)t->F * 3, sizeof(double));
    r->rhs = elsa_malloc(ctx, (size_t)t->F * 9 + (size_t)t->V * 3, sizeof(double));
    r->sol = elsa_malloc(ctx, (size_t)t->F * 9 + (size_t)t->V * 3, sizeof(double));
    r->G = elsa_malloc(ctx, (size_t)t->F * 9, sizeof(double));
    r->M = elsa_malloc(ctx, (size_t)t->E * 9, sizeof(double));
    int rc = (!r->face_fixed || !r->vertex_fixed || !r->psi || !r->rhs || !r->sol || !r->G ||
              !r->M) ? ELSA_ENOMEM : ELSA_OK;
    if (!rc) {
        choose_anchors(r);
        rc = build_frame_pattern(ctx, r);
    }
    if (!rc)
        rc = build_position_system(ctx, r);
    if (rc) {
        elsa_reconstructor_free(&r);
        return rc;
    }
    *out = r;
    return ELSA_OK;
}

/* Side directions of every face's planar layout. */
static void layouts(elsa_reconstructor *r, const double *L)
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

static int solve_frames(elsa_context *ctx, elsa_reconstructor *r, const double *beta,
                        elsa_reconstruct_report *rep)
{
    const elsa_topology *t = r->t;
    const int32_t n = 3 * t->F;
    double *A = elsa_spd_values(r->frames), *B = r->rhs;
    memset(A, 0, sizeof(double) * (size_t)elsa_spd_nnz(r->frames));
    memset(B, 0, sizeof(double) * (size_t)n * 3);
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        double p1 = r->psi[3 * f1 + side_of(t, f1, e)];
        double p2 = r->psi[3 * f2 + side_of(t, f2, e)] + M_PI;
        double *M = r->M + 9 * e;
        transition(p1, beta[e], p2, M);
        int x1 = r->face_fixed[f1], x2 = r->face_fixed[f2];
        for (int a = 0; a < 3; a++) {
            if (!x1)
                A[r->fdiag[3 * f1 + a]] += 1.0;
            if (!x2)
                A[r->fdiag[3 * f2 + a]] += 1.0;
        }
        if (!x1 && !x2) {
            for (int k = 0; k < 9; k++)
                A[r->edge_slot[9 * e + k]] -= M[k];
        } else if (x1 && !x2) { /* x_f2 = M^T x_f1 with x_f1 = e_r known */
            for (int rr = 0; rr < 3; rr++)
                for (int c = 0; c < 3; c++)
                    B[(3 * f2 + c) + (size_t)rr * n] += M[3 * rr + c];
        } else if (x2 && !x1) { /* x_f1 = M x_f2 with x_f2 = e_r known */
            for (int rr = 0; rr < 3; rr++)
                for (int c = 0; c < 3; c++)
                    B[(3 * f1 + c) + (size_t)rr * n] += M[3 * c + rr];
        }
    }
    for (int32_t f = 0; f < t->F; f++)
        if (r->face_fixed[f])
            for (int a = 0; a < 3; a++) {
                A[r->fdiag[3 * f + a]] = 1.0;
                B[(3 * f + a) + (size_t)a * n] = 1.0;
            }
    int rc = elsa_spd_factor(ctx, r->frames, 0.0);
    if (!rc)
        rc = elsa_spd_solve(ctx, r->frames, 3, B, r->sol);
    if (rc)
        return elsa_error_prefix(ctx, "frame solve: ");
    /* G_f[row][col] = x_f^(row)[col] */
    for (int32_t f = 0; f < t->F; f++)
        for (int rr = 0; rr < 3; rr++)
            for (int c = 0; c < 3; c++)
                r->G[9 * f + 3 * rr + c] = r->sol[(3 * f + c) + (size_t)rr * n];
    /* Residual of the frame equations before orthogonalisation. */
    double res = 0;
    int32_t nint = 0;
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e))
            continue;
        const double *G1 = r->G + 9 * t->edge_faces[2 * e], *G2 = r->G + 9 * t->edge_faces[2 * e + 1];
        const double *M = r->M + 9 * e;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double v = G2[3 * i + j] - (G1[3 * i] * M[j] + G1[3 * i + 1] * M[3 + j] +
                                            G1[3 * i + 2] * M[6 + j]);
                res += v * v;
            }
        nint++;
    }
    rep->frame_residual = nint ? sqrt(res / nint) : 0;
    double worst = 0;
    for (int32_t f = 0; f < t->F; f++) {
        double R[9];
        rc = elsa_nearest_rotation(ctx, r->G + 9 * f, R);
        if (rc)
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

/* World vector of side k of face f: R_f d_k. */
static void side_vector(const elsa_reconstructor *r, const double *L, int32_t f, int k, double *c)
{
    double l = L[r->t->face_edges[3 * f + k]], p = r->psi[3 * f + k];
    double d0 = l * cos(p), d1 = l * sin(p);
    const double *R = r->G + 9 * f;
    for (int i = 0; i < 3; i++)
        c[i] = R[3 * i] * d0 + R[3 * i + 1] * d1;
}

static int solve_positions(elsa_context *ctx, elsa_reconstructor *r, const double *L, double *X,
                           elsa_reconstruct_report *rep)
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

int elsa_reconstruct(elsa_context *ctx, elsa_reconstructor *r, const double *L, const double *beta,
                     double *X, elsa_reconstruct_report *report)
{
    elsa_reconstruct_report rep = {0};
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
