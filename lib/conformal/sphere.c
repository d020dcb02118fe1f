/* elsa conformal: the discrete conformal map of a genus-0 mesh to the unit
 * sphere (Springborn, Schroeder, Pinkall 2008, section 5): rescale the pole's
 * star, remove the pole, flatten, lay out, lift stereographically, centre. */
#include "conformal/conformal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/geometry.h"
#include "mesh/rigid.h"

void elsa_conformal_sphere_free(elsa_conformal_sphere **s)
{
    if (!s || !*s)
        return;
    elsa_free((*s)->u);
    elsa_free((*s)->X);
    elsa_free((*s)->plane);
    elsa_free(*s);
    *s = NULL;
}

static int32_t default_pole(const elsa_topology *t)
{
    int32_t best = 0;
    for (int32_t v = 1; v < t->V; v++)
        if (elsa_topology_degree(t, v) > elsa_topology_degree(t, best))
            best = v;
    return best;
}

/* The deepest face of the disk D: the largest 3 min + sum of its vertices'
 * depths (graph distance from the boundary, filled into depth); queue is
 * max(V, F) ints of work. */
static int32_t deepest_face(const elsa_topology *D, int32_t *depth, int32_t *queue)
{
    int32_t head = 0, tail = 0;
    for (int32_t v = 0; v < D->V; v++) {
        depth[v] = D->vertex_boundary[v] ? 0 : -1;
        if (!depth[v])
            queue[tail++] = v;
    }
    while (head < tail) {
        int32_t v = queue[head++];
        for (int32_t k = D->ring_start[v]; k < D->ring_start[v + 1]; k++) {
            int32_t w = D->ring_vertex[k];
            if (depth[w] < 0) {
                depth[w] = depth[v] + 1;
                queue[tail++] = w;
            }
        }
    }
    int32_t f0 = 0, best = -1;
    for (int32_t f = 0; f < D->F; f++) {
        const int32_t *v = D->faces + 3 * f;
        int32_t m = depth[v[0]] < depth[v[1]] ? depth[v[0]] : depth[v[1]];
        m = m < depth[v[2]] ? m : depth[v[2]];
        int32_t s = 3 * m + depth[v[0]] + depth[v[1]] + depth[v[2]];
        if (s > best) {
            best = s;
            f0 = f;
        }
    }
    return f0;
}

/* Face f0 of D at the origin, its first side along +x, counter-clockwise. */
static void place_first(const elsa_topology *D, const double *l, int32_t f0, double *Y,
                        uint8_t *placed)
{
    const int32_t *v = D->faces + 3 * f0, *fe = D->face_edges + 3 * f0;
    double l0 = l[fe[0]], l1 = l[fe[1]], l2 = l[fe[2]];
    double a = elsa_corner_angle(l1, l2, l0);
    Y[2 * v[0]] = 0;
    Y[2 * v[0] + 1] = 0;
    Y[2 * v[1]] = l0;
    Y[2 * v[1] + 1] = 0;
    Y[2 * v[2]] = l2 * cos(a);
    Y[2 * v[2] + 1] = l2 * sin(a);
    placed[v[0]] = placed[v[1]] = placed[v[2]] = 1;
}

/* Places the third vertex of face g, reached from face f over its side s,
 * unless it is placed already. */
static void place_across(const elsa_topology *D, const double *l, int32_t f, int s, int32_t g,
                         double *Y, uint8_t *placed)
{
    const int32_t *gv = D->faces + 3 * g, *ge = D->face_edges + 3 * g;
    int32_t q = D->faces[3 * f + (s + 1) % 3], kq = 0;
    while (gv[kq] != q)
        kq++;
    int32_t p = gv[(kq + 1) % 3], rv = gv[(kq + 2) % 3];
    if (placed[rv])
        return;
    /* corner kq of g lies opposite side kq + 1; side kq + 2 is r -> q */
    double a = elsa_corner_angle(l[ge[(kq + 1) % 3]], l[ge[(kq + 2) % 3]], l[ge[kq]]);
    double lqr = l[ge[(kq + 2) % 3]];
    double dx = Y[2 * p] - Y[2 * q], dy = Y[2 * p + 1] - Y[2 * q + 1];
    double n = hypot(dx, dy);
    dx /= n;
    dy /= n;
    double c = cos(a), sn = sin(a);
    Y[2 * rv] = Y[2 * q] + lqr * (c * dx - sn * dy);
    Y[2 * rv + 1] = Y[2 * q + 1] + lqr * (sn * dx + c * dy);
    placed[rv] = 1;
}

/* Lays the disk D with lengths l out in the plane (Y, Vd x 2), face by face,
 * breadth first from the face deepest inside (farthest from the boundary in
 * the vertex graph), so that error accumulates over as few faces as
 * possible.  Orientation: faces counter-clockwise. */
static int layout(elsa_context *ctx, const elsa_topology *D, const double *l, double *Y)
{
    int32_t V = D->V, F = D->F;
    int32_t *depth = elsa_malloc(ctx, (size_t)V, sizeof *depth);
    int32_t *queue = elsa_malloc(ctx, (size_t)(V > F ? V : F), sizeof *queue);
    uint8_t *placed = elsa_malloc(ctx, (size_t)V, 1), *done = elsa_malloc(ctx, (size_t)F, 1);
    if (!depth || !queue || !placed || !done) {
        elsa_free(depth);
        elsa_free(queue);
        elsa_free(placed);
        elsa_free(done);
        return ELSA_ENOMEM;
    }
    const int32_t f0 = deepest_face(D, depth, queue);
    for (int32_t i = 0; i < 2 * V; i++)
        Y[i] = NAN;
    place_first(D, l, f0, Y, placed);
    int32_t head = 0, tail = 0;
    queue[tail++] = f0;
    done[f0] = 1;
    while (head < tail) {
        int32_t f = queue[head++];
        for (int s = 0; s < 3; s++) {
            int32_t e = D->face_edges[3 * f + s];
            int32_t g = D->edge_faces[2 * e] == f ? D->edge_faces[2 * e + 1] : D->edge_faces[2 * e];
            if (g < 0 || done[g])
                continue;
            place_across(D, l, f, s, g, Y, placed);
            done[g] = 1;
            queue[tail++] = g;
        }
    }
    elsa_free(depth);
    elsa_free(queue);
    elsa_free(placed);
    elsa_free(done);
    return ELSA_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The ball isometry sending a (|a| < 1) to 0, on unit vectors:
 * x -> (1 - |a|^2)(x - a) / |x - a|^2 - a, renormalised against rounding. */
static void moebius(const double a[3], int32_t V, const double *P, double *Q)
{
    double aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    for (int32_t i = 0; i < V; i++) {
        double d[3] = {P[3 * i] - a[0], P[3 * i + 1] - a[1], P[3 * i + 2] - a[2]};
        double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], q[3], n = 0;
        for (int k = 0; k < 3; k++) {
            q[k] = (1 - aa) * d[k] / dd - a[k];
            n += q[k] * q[k];
        }
        n = sqrt(n);
        for (int k = 0; k < 3; k++)
            Q[3 * i + k] = q[k] / n;
    }
}

static void centroid(int32_t V, const double *P, double c[3])
{
    c[0] = c[1] = c[2] = 0;
    for (int32_t i = 0; i < V; i++)
        for (int k = 0; k < 3; k++)
            c[k] += P[3 * i + k];
    for (int k = 0; k < 3; k++)
        c[k] /= V;
}

static double norm3(const double c[3])
{
    return sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

/* Solves the 3 x 3 system A x = b (A row-major) by Cramer's rule; returns 0
 * when A is singular. */
static int solve3(const double A[9], const double b[3], double x[3])
{
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    if (!(fabs(det) > 0) || !isfinite(det))
        return 0;
    for (int k = 0; k < 3; k++) {
        double M[9];
        memcpy(M, A, sizeof M);
        for (int r = 0; r < 3; r++)
            M[3 * r + k] = b[r];
        x[k] = (M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
                M[2] * (M[3] * M[7] - M[4] * M[6])) / det;
    }
    return 1;
}

/* Moebius centring: Newton on a -> centroid(phi_a(P)) = 0 (the Douady-Earle
 * barycentre; unique), Jacobian by central differences, steps halved until
 * the centroid shrinks.  Returns the iterations, or -1 out of memory. */
static int centre(elsa_context *ctx, int32_t V, double *P, double tol, double *cnorm)
{
    double *Q = elsa_malloc(ctx, 3 * (size_t)V, sizeof *Q);
    if (!Q)
        return -1;
    double c[3];
    centroid(V, P, c);
    double cn = norm3(c);
    int it = 0;
    for (; it < 100 && cn > tol; it++) {
        double J[9], h = 1e-6;
        for (int k = 0; k < 3; k++) {
            double a[3] = {0, 0, 0}, cp[3], cm[3];
            a[k] = h;
            moebius(a, V, P, Q);
            centroid(V, Q, cp);
            a[k] = -h;
            moebius(a, V, P, Q);
            centroid(V, Q, cm);
            for (int r = 0; r < 3; r++)
                J[3 * r + k] = (cp[r] - cm[r]) / (2 * h);
        }
        double a[3], mc[3] = {-c[0], -c[1], -c[2]};
        if (!solve3(J, mc, a))
            break;
        double an = norm3(a);
        if (an > 0.5)
            for (int k = 0; k < 3; k++)
                a[k] *= 0.5 / an;
        int ok = 0;
        for (int hv = 0; hv < 40 && !ok; hv++) {
            double cq[3];
            moebius(a, V, P, Q);
            centroid(V, Q, cq);
            if (norm3(cq) < cn) {
                ok = 1;
                memcpy(P, Q, sizeof(double) * 3 * (size_t)V);
                memcpy(c, cq, sizeof c);
                cn = norm3(cq);
            } else
                for (int k = 0; k < 3; k++)
                    a[k] *= 0.5;
        }
        if (!ok)
            break;
    }
    elsa_free(Q);
    *cnorm = cn;
    return it;
}

/* Closed-mesh checks shared with the command line. */
static int check_sphere_topology(elsa_context *ctx, const elsa_topology *t)
{
    if (t->n_components != 1)
        return elsa_error(ctx, ELSA_EINPUT, "the mesh has %d connected components; the "
                          "conformal map to the sphere needs one closed genus-0 surface",
                          t->n_components);
    if (t->n_boundary_loops > 0)
        return elsa_error(ctx, ELSA_EINPUT, "the mesh is not closed: %d boundary loop%s "
                          "(%d boundary edges); close %s first (elsa close-holes)",
                          t->n_boundary_loops, t->n_boundary_loops == 1 ? "" : "s",
                          t->n_boundary_edges, t->n_boundary_loops == 1 ? "it" : "them");
    if (t->genus != 0)
        return elsa_error(ctx, ELSA_EINPUT, "the mesh has genus %d (Euler characteristic %d): "
                          "only a closed genus-0 surface maps conformally to the sphere",
                          t->genus, t->euler);
    return ELSA_OK;
}

typedef struct sphere_ws {
    elsa_topology *D;
    int32_t *old_of, *new_of, *dfaces;
    double *u0, *Ld, *Theta, *w, *Lf, *Y, *b;
    uint8_t *fixed;
} sphere_ws;

static void sphere_ws_free(sphere_ws *s)
{
    elsa_topology_free(&s->D);
    elsa_free(s->old_of);
    elsa_free(s->new_of);
    elsa_free(s->dfaces);
    elsa_free(s->u0);
    elsa_free(s->Ld);
    elsa_free(s->Theta);
    elsa_free(s->w);
    elsa_free(s->Lf);
    elsa_free(s->Y);
    elsa_free(s->b);
    elsa_free(s->fixed);
}

/* Step 1, rescaling the star: u0_j = 2 log(m / l_pj) on the neighbours of the
 * pole, m the mean star length, so every star edge becomes m. */
static void star_factors(const elsa_topology *t, const double *L, int32_t pole, double *u0)
{
    double m = 0;
    int32_t deg = elsa_topology_degree(t, pole);
    for (int32_t k = t->ring_start[pole]; k < t->ring_start[pole + 1]; k++)
        m += L[t->ring_edge[k]];
    m /= deg;
    for (int32_t k = t->ring_start[pole]; k < t->ring_start[pole + 1]; k++)
        u0[t->ring_vertex[k]] = 2 * log(m / L[t->ring_edge[k]]);
}

/* Step 2, removing the pole: the disk s->D with the rescaled lengths s->Ld,
 * and the workspaces of the later steps. */
static int disk(elsa_context *ctx, const elsa_topology *t, const double *L, int32_t pole,
                int32_t Fd, sphere_ws *s)
{
    const int32_t V = t->V, Vd = V - 1;
    for (int32_t v = 0, n = 0; v < V; v++) {
        s->new_of[v] = v == pole ? -1 : n;
        if (v != pole)
            s->old_of[n++] = v;
    }
    for (int32_t f = 0, n = 0; f < t->F; f++) {
        const int32_t *fv = t->faces + 3 * f;
        if (fv[0] == pole || fv[1] == pole || fv[2] == pole)
            continue;
        for (int k = 0; k < 3; k++)
            s->dfaces[3 * n + k] = s->new_of[fv[k]];
        n++;
    }
    int rc = elsa_topology_alloc(ctx, Vd, Fd, s->dfaces, &s->D);
    if (rc) {
        elsa_error_prefix(ctx, "conformal sphere: the mesh without pole %d: ", pole);
        return rc;
    }
    const elsa_topology *D = s->D;
    s->Ld = elsa_malloc(ctx, (size_t)D->E, sizeof *s->Ld);
    s->Lf = elsa_malloc(ctx, (size_t)D->E, sizeof *s->Lf);
    s->Theta = elsa_malloc(ctx, (size_t)Vd, sizeof *s->Theta);
    s->w = elsa_malloc(ctx, (size_t)Vd, sizeof *s->w);
    s->Y = elsa_malloc(ctx, 2 * (size_t)Vd, sizeof *s->Y);
    s->fixed = elsa_malloc(ctx, (size_t)Vd, 1);
    if (!s->Ld || !s->Lf || !s->Theta || !s->w || !s->Y || !s->fixed)
        return ELSA_ENOMEM;
    for (int32_t e = 0; e < D->E; e++) {
        int32_t a = s->old_of[D->edges[2 * e]], b = s->old_of[D->edges[2 * e + 1]];
        s->Ld[e] = exp(0.5 * (s->u0[a] + s->u0[b])) * L[elsa_topology_edge(t, a, b)];
    }
    return ELSA_OK;
}

/* Step 3, flattening: 2 pi inside, u = 0 on the former neighbours (the
 * boundary).  A degenerate face at the solution is ELSA_ENUMERIC with its
 * vertices in bad. */
static int flattening(elsa_context *ctx, sphere_ws *s, const elsa_conformal_options *o,
                      int32_t pole, elsa_conformal_sphere *r, int32_t bad[3])
{
    const elsa_topology *D = s->D;
    for (int32_t i = 0; i < D->V; i++) {
        s->Theta[i] = 2 * M_PI;
        s->fixed[i] = D->vertex_boundary[i];
    }
    double tf = elsa_now();
    int rc = elsa_conformal_factors(ctx, D, s->Ld, s->Theta, s->fixed, s->w, o, &r->flatten);
    r->seconds_flatten = elsa_now() - tf;
    if (rc) {
        elsa_error_prefix(ctx, "conformal sphere: flattening: ");
        return rc;
    }
    if (r->flatten.degenerate_faces == 0)
        return ELSA_OK;
    const int32_t *fv = D->faces + 3 * r->flatten.first_degenerate;
    for (int k = 0; k < 3; k++)
        bad[k] = s->old_of[fv[k]];
    return elsa_error(ctx, ELSA_ENUMERIC, "no flip-free conformal map to the sphere with pole "
                      "%d: at the solution of the flattening %d face%s violate%s a triangle "
                      "inequality (first: the face with vertices %d %d %d); the paper's "
                      "extended energy has its minimum there, but no triangle mesh realises "
                      "it (try another pole)", pole, r->flatten.degenerate_faces,
                      r->flatten.degenerate_faces == 1 ? "" : "s",
                      r->flatten.degenerate_faces == 1 ? "s" : "", bad[0], bad[1], bad[2]);
}

/* Step 4, the layout in the plane s->Y, centred at the vertex centroid, of
 * median radius 1. */
static int plane_layout(elsa_context *ctx, sphere_ws *s)
{
    const elsa_topology *D = s->D;
    const int32_t Vd = D->V;
    elsa_conformal_lengths(D, s->Ld, s->w, 1, s->Lf);
    int rc = layout(ctx, D, s->Lf, s->Y);
    if (rc)
        return rc;
    double cx = 0, cy = 0;
    for (int32_t i = 0; i < Vd; i++) {
        cx += s->Y[2 * i];
        cy += s->Y[2 * i + 1];
    }
    cx /= Vd;
    cy /= Vd;
    double *rad = s->Theta; /* reuse as work */
    for (int32_t i = 0; i < Vd; i++) {
        s->Y[2 * i] -= cx;
        s->Y[2 * i + 1] -= cy;
        rad[i] = hypot(s->Y[2 * i], s->Y[2 * i + 1]);
    }
    qsort(rad, (size_t)Vd, sizeof *rad, cmp_double);
    double med = rad[Vd / 2] > 0 ? rad[Vd / 2] : 1;
    for (int32_t i = 0; i < 2 * Vd; i++)
        s->Y[i] /= med;
    return ELSA_OK;
}

/* Step 5, the inverse stereographic projection, pole at (0, 0, -1). */
static void stereographic_lift(const sphere_ws *s, int32_t pole, elsa_conformal_sphere *r)
{
    for (int32_t i = 0; i < s->D->V; i++) {
        double x = s->Y[2 * i], y = s->Y[2 * i + 1], q = x * x + y * y;
        int32_t v = s->old_of[i];
        r->plane[2 * v] = x;
        r->plane[2 * v + 1] = y;
        r->X[3 * v] = 2 * x / (1 + q);
        r->X[3 * v + 1] = 2 * y / (1 + q);
        r->X[3 * v + 2] = (1 - q) / (1 + q);
    }
    r->plane[2 * pole] = r->plane[2 * pole + 1] = NAN;
    r->X[3 * pole] = r->X[3 * pole + 1] = 0;
    r->X[3 * pole + 2] = -1;
}

/* Step 6a, Moebius centring (with o->centre; else only the centroid's norm). */
static int moebius_centring(elsa_context *ctx, const elsa_conformal_options *o,
                            elsa_conformal_sphere *r)
{
    double tc = elsa_now();
    if (o->centre) {
        r->centring_iterations = centre(ctx, r->V, r->X, o->centre_tol, &r->centroid_norm);
        if (r->centring_iterations < 0)
            return ELSA_ENOMEM;
        if (r->centroid_norm > 1e-8)
            return elsa_error(ctx, ELSA_ENUMERIC, "conformal sphere: Moebius centring stopped "
                              "at |centroid| %.3g after %d iteration%s", r->centroid_norm,
                              r->centring_iterations, r->centring_iterations == 1 ? "" : "s");
    } else {
        double c[3];
        centroid(r->V, r->X, c);
        r->centroid_norm = norm3(c);
    }
    r->seconds_centre = elsa_now() - tc;
    return ELSA_OK;
}

/* Step 6b, the rotation of the sphere onto Xref, centred and scaled to RMS
 * radius 1. */
static int alignment(elsa_context *ctx, const double *Xref, elsa_conformal_sphere *r)
{
    const int32_t V = r->V;
    double *Xn = elsa_malloc(ctx, 3 * (size_t)V, sizeof *Xn), c[3], rr = 0, R[9], tt[3];
    if (!Xn)
        return ELSA_ENOMEM;
    centroid(V, Xref, c);
    for (int32_t i = 0; i < V; i++)
        for (int k = 0; k < 3; k++) {
            Xn[3 * i + k] = Xref[3 * i + k] - c[k];
            rr += Xn[3 * i + k] * Xn[3 * i + k];
        }
    rr = sqrt(rr / V);
    for (int32_t i = 0; i < 3 * V; i++)
        Xn[i] /= rr > 0 ? rr : 1;
    int rc = elsa_rigid_fit(ctx, V, r->X, Xn, NULL, R, tt);
    elsa_free(Xn);
    if (rc)
        return rc;
    double zero[3] = {0, 0, 0};
    elsa_rigid_apply(V, r->X, R, zero);
    return ELSA_OK;
}

/* Step 7, the factors from the chords s->b, with the per-corner spread; lo
 * is V doubles of work. */
static int chord_factors(elsa_context *ctx, const elsa_topology *t, const double *L,
                         const double *chord, double *lo, elsa_conformal_sphere *r)
{
    const int32_t V = t->V;
    double *hi = elsa_malloc(ctx, (size_t)V, sizeof *hi);
    int32_t *cnt = elsa_malloc(ctx, (size_t)V, sizeof *cnt);
    if (!hi || !cnt) {
        elsa_free(hi);
        elsa_free(cnt);
        return ELSA_ENOMEM;
    }
    for (int32_t v = 0; v < V; v++) {
        r->u[v] = 0;
        lo[v] = INFINITY;
        hi[v] = -INFINITY;
    }
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *fv = t->faces + 3 * f, *fe = t->face_edges + 3 * f;
        double q[3];
        for (int sd = 0; sd < 3; sd++)
            q[sd] = log(chord[fe[sd]] / L[fe[sd]]);
        for (int c = 0; c < 3; c++) {
            /* corner c: sides c and c + 2 meet there, side c + 1 is opposite */
            double est = q[c] + q[(c + 2) % 3] - q[(c + 1) % 3];
            int32_t v = fv[c];
            r->u[v] += est;
            cnt[v]++;
            lo[v] = fmin(lo[v], est);
            hi[v] = fmax(hi[v], est);
        }
    }
    r->conformal_residual = 0;
    for (int32_t v = 0; v < V; v++) {
        r->u[v] /= cnt[v];
        r->conformal_residual = fmax(r->conformal_residual, hi[v] - lo[v]);
    }
    elsa_free(hi);
    elsa_free(cnt);
    return ELSA_OK;
}

/* Step 8, the checks: radius, signed spherical area (Van Oosterom-Strackee). */
static void sphere_checks(const elsa_topology *t, elsa_conformal_sphere *r)
{
    r->radius_error = 0;
    for (int32_t v = 0; v < t->V; v++)
        r->radius_error = fmax(r->radius_error, fabs(norm3(r->X + 3 * v) - 1));
    r->spherical_area = 0;
    r->inverted_faces = 0;
    for (int32_t f = 0; f < t->F; f++) {
        const double *a = r->X + 3 * t->faces[3 * f], *b = r->X + 3 * t->faces[3 * f + 1],
                     *c = r->X + 3 * t->faces[3 * f + 2];
        double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
                        b[0] * c[1] - b[1] * c[0]};
        double num = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
        double den = 1 + (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) +
                     (b[0] * c[0] + b[1] * c[1] + b[2] * c[2]) +
                     (c[0] * a[0] + c[1] * a[1] + c[2] * a[2]);
        double A = 2 * atan2(num, den);
        r->spherical_area += A;
        r->inverted_faces += A < 0;
    }
}

/* Steps 1 to 8 on the workspace s and the result r. */
static int sphere_steps(elsa_context *ctx, const elsa_topology *t, const double *L,
                        const double *Xref, const elsa_conformal_options *o, int32_t pole,
                        int32_t Fd, sphere_ws *s, elsa_conformal_sphere *r, int32_t bad[3])
{
    star_factors(t, L, pole, s->u0);
    int rc = disk(ctx, t, L, pole, Fd, s);
    if (!rc)
        rc = flattening(ctx, s, o, pole, r, bad);
    if (!rc)
        rc = plane_layout(ctx, s);
    if (rc)
        return rc;
    stereographic_lift(s, pole, r);
    rc = moebius_centring(ctx, o, r);
    if (!rc && Xref && o->align)
        rc = alignment(ctx, Xref, r);
    if (rc)
        return rc;
    elsa_mesh_edge_lengths(t, r->X, s->b);
    rc = chord_factors(ctx, t, L, s->b, s->u0, r);
    if (!rc)
        sphere_checks(t, r);
    return rc;
}

/* The map with a given pole; on a degenerate flattening returns
 * ELSA_ENUMERIC with the first degenerate face's vertices in bad. */
static int sphere_at(elsa_context *ctx, const elsa_topology *t, const double *L,
                     const double *Xref, elsa_conformal_options o, int32_t pole,
                     elsa_conformal_sphere **out, int32_t bad[3])
{
    double t0 = elsa_now();
    int rc;
    int32_t V = t->V;
    int32_t Vd = V - 1, Fd = t->F - elsa_topology_degree(t, pole);
    sphere_ws s = {0};
    elsa_conformal_sphere *r = elsa_malloc(ctx, 1, sizeof *r);
    s.old_of = elsa_malloc(ctx, (size_t)Vd, sizeof *s.old_of);
    s.new_of = elsa_malloc(ctx, (size_t)V, sizeof *s.new_of);
    s.dfaces = elsa_malloc(ctx, 3 * (size_t)Fd, sizeof *s.dfaces);
    s.u0 = elsa_malloc(ctx, (size_t)V, sizeof *s.u0);
    s.b = elsa_malloc(ctx, (size_t)t->E, sizeof *s.b);
    if (r) {
        r->u = elsa_malloc(ctx, (size_t)V, sizeof *r->u);
        r->X = elsa_malloc(ctx, 3 * (size_t)V, sizeof *r->X);
        r->plane = elsa_malloc(ctx, 2 * (size_t)V, sizeof *r->plane);
    }
    if (!r || !r->u || !r->X || !r->plane || !s.old_of || !s.new_of || !s.dfaces || !s.u0 ||
        !s.b)
        rc = ELSA_ENOMEM;
    else {
        r->V = V;
        r->pole = pole;
        rc = sphere_steps(ctx, t, L, Xref, &o, pole, Fd, &s, r, bad);
        r->seconds_total = elsa_now() - t0;
    }
    sphere_ws_free(&s);
    if (rc) {
        elsa_conformal_sphere_free(&r);
        return rc;
    }
    *out = r;
    return ELSA_OK;
}

int elsa_conformal_sphere_alloc(elsa_context *ctx, const elsa_topology *t, const double *L,
                                const double *Xref, const elsa_conformal_options *opts,
                                elsa_conformal_sphere **out)
{
    elsa_conformal_options o = opts ? *opts : elsa_conformal_options_default();
    if (!t || !L || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal sphere: NULL argument");
    int rc = check_sphere_topology(ctx, t);
    if (rc)
        return rc;
    if (o.pole < -1 || o.pole >= t->V)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal sphere: pole %d out of range 0..%d",
                          o.pole, t->V - 1);
    if (!(o.centre_tol > 0) || !isfinite(o.centre_tol))
        return elsa_error(ctx, ELSA_EUSAGE, "conformal sphere: centring tolerance %g is not "
                          "positive and finite", o.centre_tol);
    if (!(o.defect_tol > 0) || !isfinite(o.defect_tol) || o.max_iterations < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal sphere: defect tolerance %g or "
                          "iterations %d invalid", o.defect_tol, o.max_iterations);
    rc = elsa_mesh_lengths_check(ctx, t, L, NULL);
    if (rc)
        return elsa_error_prefix(ctx, "input lengths: ");
    if (o.pole >= 0) {
        int32_t bad[3];
        rc = sphere_at(ctx, t, L, Xref, o, o.pole, out, bad);
        if (!rc)
            (*out)->poles_tried = 1;
        return rc;
    }
    /* Automatic pole: the vertex of highest degree; when its flattening has a
     * degenerate face (the pole lies inside that face's circumcircle on the
     * sphere, so stereographic projection from it would flip the face), the
     * face's vertex of highest degree not yet tried, up to 8 poles. */
    int32_t tried[8], ntried = 0, pole = default_pole(t);
    char first_msg[1024] = "";
    for (;;) {
        int32_t bad[3] = {-1, -1, -1};
        tried[ntried++] = pole;
        rc = sphere_at(ctx, t, L, Xref, o, pole, out, bad);
        if (!rc) {
            (*out)->poles_tried = ntried;
            return ELSA_OK;
        }
        if (rc != ELSA_ENUMERIC || bad[0] < 0 || ntried == 8)
            break;
        if (!*first_msg)
            snprintf(first_msg, sizeof first_msg, "%s", elsa_context_message(ctx));
        int32_t next = -1;
        for (int k = 0; k < 3; k++) {
            int used = 0;
            for (int j = 0; j < ntried; j++)
                used |= tried[j] == bad[k];
            if (!used && (next < 0 || elsa_topology_degree(t, bad[k]) >
                                          elsa_topology_degree(t, next)))
                next = bad[k];
        }
        if (next < 0)
            break;
        elsa_context_clear(ctx);
        pole = next;
    }
    if (rc == ELSA_ENUMERIC && ntried > 1) {
        char last[1024];
        snprintf(last, sizeof last, "%s", elsa_context_message(ctx));
        return elsa_error(ctx, ELSA_ENUMERIC, "%s (tried %d poles; with the first, %d: %s)",
                          last, ntried, tried[0], first_msg);
    }
    return rc;
}
