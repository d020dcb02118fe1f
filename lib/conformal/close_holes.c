/* elsa conformal: closing the boundary loops of a mesh (a face scan's
 * openings) so that it becomes a closed surface. */
#include "conformal/conformal.h"
#include "mesh/geometry.h"

#include <math.h>
#include <string.h>

static double dist3(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* The fill of one hole (new vertices [nv0, nv), new faces
 * [nf0, nf)) must be geometry elsa can use and read back: finite
 * coordinates, no zero-length edge, no face of zero area (by side lengths,
 * as elsa_triangle_area sees it).  Rounding can break these for extreme
 * inputs (coordinates near the double range, or hole sizes lost next to
 * their position); bulge is bounded so a sane mesh never does. */
static int check_fill(elsa_context *ctx, const elsa_mesh *r, int32_t hole, int32_t first,
                      int32_t nv0, int32_t nv, int32_t nf0, int32_t nf)
{
    for (int32_t v = nv0; v < nv; v++)
        for (int d = 0; d < 3; d++)
            if (!isfinite(r->X[3 * v + d]))
                return elsa_error(ctx, ELSA_EINPUT,
                                  "close holes: hole %d (at vertex %d): new vertex %d has a "
                                  "non-finite coordinate (%g)",
                                  hole, first, v, r->X[3 * v + d]);
    for (int32_t f = nf0; f < nf; f++) {
        const int32_t *q = r->faces + 3 * f;
        double L[3];
        for (int k = 0; k < 3; k++) {
            int32_t a = q[k], b = q[(k + 1) % 3];
            L[k] = dist3(r->X + 3 * a, r->X + 3 * b);
            if (!(L[k] > 0) || !isfinite(L[k]))
                return elsa_error(ctx, ELSA_EINPUT,
                                  "close holes: hole %d (at vertex %d): new face %d has a %s "
                                  "edge between vertices %d and %d",
                                  hole, first, f, L[k] > 0 ? "non-finite" : "zero-length", a, b);
        }
        if (!(elsa_triangle_area(L[0], L[1], L[2]) > 0))
            return elsa_error(ctx, ELSA_EINPUT,
                              "close holes: hole %d (at vertex %d): new face %d (vertices %d, "
                              "%d, %d) is degenerate (zero area)",
                              hole, first, f, q[0], q[1], q[2]);
    }
    return ELSA_OK;
}

elsa_close_holes_options elsa_close_holes_options_default(void)
{
    elsa_close_holes_options o = {.rings = 0, .bulge = 0};
    return o;
}

int elsa_conformal_close_holes(elsa_context *ctx, const elsa_mesh *m,
                               const elsa_close_holes_options *opts, elsa_mesh **out,
                               elsa_close_holes_report *report)
{
    elsa_close_holes_options o = opts ? *opts : elsa_close_holes_options_default();
    elsa_close_holes_report rep = {0};
    if (report)
        *report = rep;
    if (!m || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "close holes: NULL argument");
    if (o.rings < 0 || o.rings > 1000)
        return elsa_error(ctx, ELSA_EUSAGE, "close holes: rings %d out of range 0..1000",
                          o.rings);
    if (!isfinite(o.bulge))
        return elsa_error(ctx, ELSA_EUSAGE, "close holes: bulge %g is not finite", o.bulge);
    if (fabs(o.bulge) > ELSA_CLOSE_HOLES_MAX_BULGE)
        return elsa_error(ctx, ELSA_EUSAGE, "close holes: bulge %g out of range -%g..%g", o.bulge,
                          ELSA_CLOSE_HOLES_MAX_BULGE, ELSA_CLOSE_HOLES_MAX_BULGE);
    elsa_topology *t = NULL;
    int rc = elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t);
    if (rc)
        return rc;
    /* next[a] = b for the boundary side a -> b of a face (one per boundary
     * vertex in a manifold). */
    int32_t nb = t->n_boundary_vertices, N = o.rings;
    int32_t *next = elsa_malloc(ctx, (size_t)m->V, sizeof *next);
    int32_t *loop = elsa_malloc(ctx, (size_t)nb + 1, sizeof *loop);
    int32_t *ring = elsa_malloc(ctx, ((size_t)N + 1) * ((size_t)nb + 1), sizeof *ring);
    if (!next || !loop || !ring) {
        rc = ELSA_ENOMEM;
        goto done;
    }
    for (int32_t v = 0; v < m->V; v++)
        next[v] = -1;
    for (int32_t f = 0; f < m->F; f++)
        for (int s = 0; s < 3; s++)
            if (!elsa_topology_edge_interior(t, t->face_edges[3 * f + s]))
                next[m->faces[3 * f + s]] = m->faces[3 * f + (s + 1) % 3];
    /* Sizes: each loop of n vertices adds 1 + N n vertices and (2N + 1) n faces. */
    int64_t addV = (int64_t)t->n_boundary_loops + (int64_t)N * nb;
    int64_t addF = (int64_t)(2 * N + 1) * nb;
    if (m->V + addV > INT32_MAX || m->F + addF > INT32_MAX) {
        rc = elsa_error(ctx, ELSA_EUSAGE, "close holes: the closed mesh would be too large");
        goto done;
    }
    elsa_mesh *r = NULL;
    rc = elsa_mesh_alloc(ctx, m->V + (int32_t)addV, m->F + (int32_t)addF, &r);
    if (rc)
        goto done;
    memcpy(r->X, m->X, sizeof(double) * 3 * (size_t)m->V);
    memcpy(r->faces, m->faces, sizeof(int32_t) * 3 * (size_t)m->F);
    int32_t nv = m->V, nf = m->F;
    for (int32_t v0 = 0; v0 < m->V; v0++) {
        if (next[v0] < 0)
            continue;
        int32_t n = 0, nv0 = nv, nf0 = nf;
        for (int32_t v = v0; next[v] >= 0;) {
            int32_t w = next[v];
            loop[n++] = v;
            next[v] = -1; /* visited */
            v = w;
        }
        rep.loops++;
        if (n > rep.longest_loop)
            rep.longest_loop = n;
        double c[3] = {0, 0, 0}, nrm[3] = {0, 0, 0}, rad = 0;
        for (int32_t i = 0; i < n; i++)
            for (int k = 0; k < 3; k++)
                c[k] += m->X[3 * loop[i] + k] / n;
        for (int32_t i = 0; i < n; i++) {
            /* the new face (b, a, c) on the side a -> b: area vector (a-b) x (c-b) */
            const double *a = m->X + 3 * loop[i], *b = m->X + 3 * loop[(i + 1) % n];
            double p[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
            double q[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
            nrm[0] += p[1] * q[2] - p[2] * q[1];
            nrm[1] += p[2] * q[0] - p[0] * q[2];
            nrm[2] += p[0] * q[1] - p[1] * q[0];
            rad += sqrt((a[0] - c[0]) * (a[0] - c[0]) + (a[1] - c[1]) * (a[1] - c[1]) +
                        (a[2] - c[2]) * (a[2] - c[2])) / n;
        }
        double nn = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        for (int k = 0; k < 3; k++)
            nrm[k] = nn > 0 ? nrm[k] / nn : 0;
        /* ring 0 is the loop; rings 1..N shrink towards the centre */
        for (int32_t i = 0; i < n; i++)
            ring[i] = loop[i];
        for (int32_t k = 1; k <= N; k++) {
            double sc = 1 - (double)k / (N + 1), h = o.bulge * rad * (1 - sc * sc);
            for (int32_t i = 0; i < n; i++) {
                const double *a = m->X + 3 * loop[i];
                for (int d = 0; d < 3; d++)
                    r->X[3 * nv + d] = c[d] + sc * (a[d] - c[d]) + h * nrm[d];
                ring[(size_t)k * n + i] = nv++;
            }
        }
        int32_t cv = nv++;
        for (int d = 0; d < 3; d++)
            r->X[3 * cv + d] = c[d] + o.bulge * rad * nrm[d];
        for (int32_t k = 1; k <= N; k++)
            for (int32_t i = 0; i < n; i++) {
                int32_t a = ring[(size_t)(k - 1) * n + i], b = ring[(size_t)(k - 1) * n + (i + 1) % n];
                int32_t a2 = ring[(size_t)k * n + i], b2 = ring[(size_t)k * n + (i + 1) % n];
                int32_t t1[6] = {b, a, a2, b, a2, b2};
                memcpy(r->faces + 3 * nf, t1, sizeof t1);
                nf += 2;
            }
        for (int32_t i = 0; i < n; i++) {
            int32_t a = ring[(size_t)N * n + i], b = ring[(size_t)N * n + (i + 1) % n];
            int32_t t1[3] = {b, a, cv};
            memcpy(r->faces + 3 * nf, t1, sizeof t1);
            nf++;
        }
        if ((rc = check_fill(ctx, r, rep.loops - 1, v0, nv0, nv, nf0, nf))) {
            elsa_mesh_free(&r);
            goto done;
        }
    }
    rep.vertices_added = nv - m->V;
    rep.faces_added = nf - m->F;
    /* The result must be a closed, consistently oriented manifold. */
    elsa_topology *tc = NULL;
    rc = elsa_topology_alloc(ctx, r->V, r->F, r->faces, &tc);
    if (!rc && tc->n_boundary_loops != 0)
        rc = elsa_error(ctx, ELSA_EINPUT, "close holes: %d boundary loop%s remain%s",
                        tc->n_boundary_loops, tc->n_boundary_loops == 1 ? "" : "s",
                        tc->n_boundary_loops == 1 ? "s" : "");
    elsa_topology_free(&tc);
    if (rc) {
        elsa_error_prefix(ctx, "close holes: the closed mesh is not a manifold: ");
        elsa_mesh_free(&r);
        goto done;
    }
    *out = r;
    if (report)
        *report = rep;
done:
    elsa_free(next);
    elsa_free(loop);
    elsa_free(ring);
    elsa_topology_free(&t);
    return rc;
}
