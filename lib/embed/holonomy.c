/* elsa embed: a tree-cotree loop basis and the SE(3) holonomy around it. */
#include "embed/holonomy.h"

#include <math.h>
#include <string.h>

#include "embed/closure.h"
#include "mesh/geometry.h"

void elsa_embed_loops_free(elsa_embed_loops **lp)
{
    if (!lp || !*lp)
        return;
    elsa_free((*lp)->start);
    elsa_free((*lp)->face);
    elsa_free((*lp)->edge);
    elsa_free(*lp);
    *lp = NULL;
}

static int32_t other_face(const elsa_topology *t, int32_t e, int32_t f)
{
    return t->edge_faces[2 * e] == f ? t->edge_faces[2 * e + 1] : t->edge_faces[2 * e];
}

/* T: breadth-first over interior edges, all boundary vertices one root. */
static void primal_tree(const elsa_topology *t, uint8_t *in_tree, uint8_t *seen, int32_t *queue)
{
    int32_t head = 0, tail = 0;
    for (int32_t v = 0; v < t->V; v++)
        if ((seen[v] = t->vertex_boundary[v]))
            queue[tail++] = v;
    for (int32_t v0 = 0; v0 <= t->V; v0++) {
        while (head < tail) {
            int32_t v = queue[head++];
            for (int32_t i = t->ring_start[v]; i < t->ring_start[v + 1]; i++) {
                int32_t e = t->ring_edge[i], w = t->ring_vertex[i];
                if (seen[w] || !elsa_topology_edge_interior(t, e))
                    continue;
                seen[w] = 1;
                in_tree[e] = 1;
                queue[tail++] = w;
            }
        }
        if (v0 < t->V && !seen[v0]) { /* a closed component */
            seen[v0] = 1;
            queue[tail++] = v0;
        }
    }
}

/* C: breadth-first over faces across interior edges not in T; parent edge
 * and depth of every face. */
static void dual_tree(const elsa_topology *t, const uint8_t *in_tree, int32_t *parent,
                      int32_t *depth, int32_t *queue)
{
    int32_t head = 0, tail = 0;
    for (int32_t f = 0; f < t->F; f++)
        parent[f] = -2;
    for (int32_t f0 = 0; f0 < t->F; f0++) {
        if (parent[f0] != -2)
            continue;
        parent[f0] = -1;
        depth[f0] = 0;
        queue[tail++] = f0;
        while (head < tail) {
            int32_t f = queue[head++];
            for (int k = 0; k < 3; k++) {
                int32_t e = t->face_edges[3 * f + k];
                if (!elsa_topology_edge_interior(t, e) || in_tree[e])
                    continue;
                int32_t g = other_face(t, e, f);
                if (parent[g] != -2)
                    continue;
                parent[g] = e;
                depth[g] = depth[f] + 1;
                queue[tail++] = g;
            }
        }
    }
}

/* Loops expected from Euler's formula: 2 g + b - (components with boundary). */
static int32_t expected_loops(elsa_context *ctx, const elsa_topology *t, int *rc)
{
    uint8_t *has = elsa_malloc(ctx, (size_t)t->n_components + 1, 1);
    if (!has) {
        *rc = ELSA_ENOMEM;
        return 0;
    }
    memset(has, 0, (size_t)t->n_components + 1);
    int32_t n = 2 * t->genus + t->n_boundary_loops;
    for (int32_t v = 0; v < t->V; v++)
        if (t->vertex_boundary[v] && !has[t->vertex_component[v]]) {
            has[t->vertex_component[v]] = 1;
            n--;
        }
    elsa_free(has);
    *rc = ELSA_OK;
    return n;
}

/* Appends the loop closed by edge e: up the cotree from its first face to
 * the common ancestor, down to its second face, back across e. */
static void append_loop(const elsa_topology *t, const int32_t *parent, const int32_t *depth,
                        int32_t e, elsa_embed_loops *lp, int32_t *pos, int32_t *down)
{
    int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
    int32_t a = f1, b = f2, nb = 0;
    while (depth[a] > depth[b]) {
        lp->face[*pos] = a;
        lp->edge[(*pos)++] = parent[a];
        a = other_face(t, parent[a], a);
    }
    while (depth[b] > depth[a]) {
        down[nb++] = b;
        b = other_face(t, parent[b], b);
    }
    while (a != b) {
        lp->face[*pos] = a;
        lp->edge[(*pos)++] = parent[a];
        a = other_face(t, parent[a], a);
        down[nb++] = b;
        b = other_face(t, parent[b], b);
    }
    /* at the ancestor a; descend along down[nb-1] .. down[0] = f2 */
    int32_t cur = a;
    for (int32_t j = nb - 1; j >= 0; j--) {
        lp->face[*pos] = cur;
        lp->edge[(*pos)++] = parent[down[j]];
        cur = down[j];
    }
    lp->face[*pos] = cur; /* f2 */
    lp->edge[(*pos)++] = e;
}

int elsa_embed_loops_alloc(elsa_context *ctx, const elsa_topology *t, elsa_embed_loops **out)
{
    int rc = ELSA_OK;
    int32_t expect = expected_loops(ctx, t, &rc);
    if (rc)
        return rc;
    elsa_embed_loops *lp = elsa_malloc(ctx, 1, sizeof *lp);
    uint8_t *in_tree = elsa_malloc(ctx, (size_t)t->E, 1);
    uint8_t *seen = elsa_malloc(ctx, (size_t)t->V, 1);
    int32_t *queue = elsa_malloc(ctx, (size_t)(t->V > t->F ? t->V : t->F), sizeof(int32_t));
    int32_t *parent = elsa_malloc(ctx, (size_t)t->F, sizeof(int32_t));
    int32_t *depth = elsa_malloc(ctx, (size_t)t->F, sizeof(int32_t));
    if (!lp || !in_tree || !seen || !queue || !parent || !depth) {
        rc = ELSA_ENOMEM;
        goto done;
    }
    memset(lp, 0, sizeof *lp);
    memset(in_tree, 0, (size_t)t->E);
    primal_tree(t, in_tree, seen, queue);
    dual_tree(t, in_tree, parent, depth, queue);
    int64_t total = 0;
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e) || in_tree[e])
            continue;
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        if (parent[f1] == e || parent[f2] == e)
            continue;
        int32_t a = f1, b = f2, m = 1;
        while (a != b) { /* loop length: both climbs plus e */
            if (depth[a] >= depth[b]) {
                a = other_face(t, parent[a], a);
            } else {
                b = other_face(t, parent[b], b);
            }
            m++;
        }
        lp->n++;
        total += m;
    }
    if (lp->n != expect) {
        rc = elsa_error(ctx, ELSA_ENUMERIC, "loop basis has %d loops where Euler's formula "
                        "gives %d (genus %d, %d boundary loops)", lp->n, expect, t->genus,
                        t->n_boundary_loops);
        goto done;
    }
    lp->start = elsa_malloc(ctx, (size_t)lp->n + 1, sizeof(int32_t));
    lp->face = elsa_malloc(ctx, (size_t)total + 1, sizeof(int32_t));
    lp->edge = elsa_malloc(ctx, (size_t)total + 1, sizeof(int32_t));
    if (!lp->start || !lp->face || !lp->edge) {
        rc = ELSA_ENOMEM;
        goto done;
    }
    int32_t pos = 0, k = 0;
    lp->start[0] = 0;
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_topology_edge_interior(t, e) || in_tree[e])
            continue;
        if (parent[t->edge_faces[2 * e]] == e || parent[t->edge_faces[2 * e + 1]] == e)
            continue;
        append_loop(t, parent, depth, e, lp, &pos, queue);
        lp->start[++k] = pos;
    }
done:
    elsa_free(in_tree);
    elsa_free(seen);
    elsa_free(queue);
    elsa_free(parent);
    elsa_free(depth);
    if (rc)
        elsa_embed_loops_free(&lp);
    else
        *out = lp;
    return rc;
}

/* Position of vertex v in face f's layout (z = 0). */
static void layout_point(const elsa_topology *t, const double *L, int32_t f, int32_t v,
                         double p[3])
{
    const int32_t *fv = t->faces + 3 * f, *fe = t->face_edges + 3 * f;
    p[0] = p[1] = p[2] = 0;
    if (v == fv[1]) {
        p[0] = L[fe[0]];
    } else if (v == fv[2]) {
        double th0 = elsa_corner_angle(L[fe[1]], L[fe[2]], L[fe[0]]);
        p[0] = L[fe[2]] * cos(th0);
        p[1] = L[fe[2]] * sin(th0);
    }
}

static void cross(const double *a, const double *b, double *c)
{
    double c0 = a[1] * b[2] - a[2] * b[1], c1 = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
    c[0] = c0;
    c[1] = c1;
}

/* y = R x (3 x 3 row-major). */
static void rotate(const double *R, const double *x, double *y)
{
    double y0 = R[0] * x[0] + R[1] * x[1] + R[2] * x[2];
    double y1 = R[3] * x[0] + R[4] * x[1] + R[5] * x[2];
    y[2] = R[6] * x[0] + R[7] * x[1] + R[8] * x[2];
    y[0] = y0;
    y[1] = y1;
}

/* The motion taking g's layout into f's across edge e: M = Rz(u) Rx(sb)
 * Rz(w)^T with u, w the directions of a -> b in f and g, and d = P - M Q
 * with P, Q the positions of a. */
static void crossing(const double *P, const double *u, const double *Q, const double *w,
                     double sb, double M[9], double d[3])
{
    double cb = cos(sb), sn = sin(sb);
    /* A = Rz(u) Rx(sb) */
    double A[9] = {u[0], -u[1] * cb, u[1] * sn, u[1], u[0] * cb, -u[0] * sn, 0, sn, cb};
    for (int i = 0; i < 3; i++) { /* M = A Rz(w)^T, Rz(w)^T = [w0 w1 0; -w1 w0 0; 0 0 1] */
        M[3 * i] = A[3 * i] * w[0] - A[3 * i + 1] * w[1];
        M[3 * i + 1] = A[3 * i] * w[1] + A[3 * i + 1] * w[0];
        M[3 * i + 2] = A[3 * i + 2];
    }
    double MQ[3];
    rotate(M, Q, MQ);
    for (int i = 0; i < 3; i++)
        d[i] = P[i] - MQ[i];
}

double elsa_embed_holonomy_residual(const elsa_topology *t, const elsa_embed_loops *lp, int32_t k,
                                    const double *L, const double *beta, double h, double r[6],
                                    double *J)
{
    const int32_t s0 = lp->start[k], m = lp->start[k + 1] - s0;
    double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, tr[3] = {0, 0, 0};
    for (int32_t i = 0; i < m; i++) {
        int32_t f = lp->face[s0 + i], g = lp->face[s0 + (i + 1) % m], e = lp->edge[s0 + i];
        int32_t a = t->edges[2 * e], b = t->edges[2 * e + 1];
        double s = t->edge_faces[2 * e] == f ? 1.0 : -1.0;
        double P[3], Pb[3], Q[3], Qb[3], u[3], w[3];
        layout_point(t, L, f, a, P);
        layout_point(t, L, f, b, Pb);
        layout_point(t, L, g, a, Q);
        layout_point(t, L, g, b, Qb);
        for (int c = 0; c < 3; c++) {
            u[c] = (Pb[c] - P[c]) / L[e];
            w[c] = (Qb[c] - Q[c]) / L[e];
        }
        if (J) { /* the edge's axis in the loop's start frame: omega, p x omega */
            double *row = J + 6 * i, p[3];
            rotate(R, u, row);
            rotate(R, P, p);
            for (int c = 0; c < 3; c++)
                p[c] += tr[c];
            cross(p, row, row + 3);
            for (int c = 0; c < 6; c++) /* the angle turned is s beta */
                row[c] *= s;
        }
        double M[9], d[3], Rd[3], RM[9];
        crossing(P, u, Q, w, s * beta[e], M, d);
        rotate(R, d, Rd);
        for (int c = 0; c < 3; c++)
            tr[c] += Rd[c];
        for (int i2 = 0; i2 < 3; i2++)
            for (int j = 0; j < 3; j++)
                RM[3 * i2 + j] = R[3 * i2] * M[j] + R[3 * i2 + 1] * M[3 + j] + R[3 * i2 + 2] * M[6 + j];
        memcpy(R, RM, sizeof R);
    }
    double q[4];
    elsa_embed_rotation_quaternion(R, q);
    const double c = sqrt(8.0);
    for (int i = 0; i < 3; i++) {
        r[i] = c * q[i + 1];
        r[3 + i] = tr[i] / h;
    }
    for (int32_t i = 0; J && i < m; i++) {
        /* spatial twist (omega, v) of a unit step: dR = [omega] R, dt = omega x t + v */
        double *row = J + 6 * i, om[3] = {row[0], row[1], row[2]}, x[3], y[3];
        cross(om, q + 1, x);
        cross(om, tr, y);
        for (int j = 0; j < 3; j++) {
            row[j] = 0.5 * c * (q[0] * om[j] + x[j]);
            row[3 + j] = (y[j] + row[3 + j]) / h;
        }
    }
    double E = 0;
    for (int i = 0; i < 6; i++)
        E += r[i] * r[i];
    return E;
}

double elsa_embed_holonomy_scale(const elsa_topology *t, const double *L)
{
    double s = 0;
    for (int32_t e = 0; e < t->E; e++)
        s += L[e];
    return t->E > 0 ? s / t->E : 1.0;
}

double elsa_embed_holonomy_energy(const elsa_topology *t, const elsa_embed_loops *lp,
                                  const double *L, const double *beta)
{
    double h = elsa_embed_holonomy_scale(t, L), E = 0, r[6];
    for (int32_t k = 0; k < lp->n; k++)
        E += elsa_embed_holonomy_residual(t, lp, k, L, beta, h, r, NULL);
    return E;
}
