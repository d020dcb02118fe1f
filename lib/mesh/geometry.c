/* elsa mesh: lengths, angles, normals, bending angles, volume. */
#include "mesh/geometry.h"

#include <math.h>

static void sub3(const double *a, const double *b, double *r)
{
    r[0] = a[0] - b[0];
    r[1] = a[1] - b[1];
    r[2] = a[2] - b[2];
}

static void cross3(const double *a, const double *b, double *r)
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void elsa_mesh_edge_lengths(const elsa_topology *t, const double *X, double *L)
{
    for (int32_t e = 0; e < t->E; e++) {
        double d[3];
        sub3(X + 3 * t->edges[2 * e + 1], X + 3 * t->edges[2 * e], d);
        L[e] = sqrt(dot3(d, d));
    }
}

double elsa_corner_angle(double a, double b, double c)
{
    if (a >= b + c)
        return M_PI;
    if (b >= a + c || c >= a + b)
        return 0.0;
    /* Kahan: angle opposite side `a` with the other two sorted p >= q. */
    double p = b > c ? b : c, q = b > c ? c : b;
    double mu = (q >= a) ? a - (p - q) : q - (p - a);
    double num = ((p - q) + a) * mu, den = (p + (q + a)) * ((p - a) + q);
    if (num <= 0)
        return 0.0;
    return 2.0 * atan(sqrt(num / den));
}

double elsa_triangle_area(double a, double b, double c)
{
    /* Kahan: sort a >= b >= c, then the stable product. */
    double s;
    if (a < b) { s = a; a = b; b = s; }
    if (b < c) { s = b; b = c; c = s; }
    if (a < b) { s = a; a = b; b = s; }
    double p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    return p > 0 ? 0.25 * sqrt(p) : 0.0;
}

void elsa_mesh_corner_angles(const elsa_topology *t, const double *L, double *theta)
{
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *fe = t->face_edges + 3 * f;
        double l0 = L[fe[0]], l1 = L[fe[1]], l2 = L[fe[2]];
        /* corner k lies opposite side (k+1)%3 */
        theta[3 * f + 0] = elsa_corner_angle(l1, l2, l0);
        theta[3 * f + 1] = elsa_corner_angle(l2, l0, l1);
        theta[3 * f + 2] = elsa_corner_angle(l0, l1, l2);
    }
}

/* Unnormalised normal (twice the area vector) of face f. */
static void face_area_vector(const elsa_topology *t, const double *X, int32_t f, double *n)
{
    const int32_t *v = t->faces + 3 * f;
    double u[3], w[3];
    sub3(X + 3 * v[1], X + 3 * v[0], u);
    sub3(X + 3 * v[2], X + 3 * v[0], w);
    cross3(u, w, n);
}

void elsa_mesh_face_normals(const elsa_topology *t, const double *X, double *N, double *A)
{
    for (int32_t f = 0; f < t->F; f++) {
        double n[3];
        face_area_vector(t, X, f, n);
        double len = sqrt(dot3(n, n));
        if (A)
            A[f] = 0.5 * len;
        if (N)
            for (int k = 0; k < 3; k++)
                N[3 * f + k] = len > 0 ? n[k] / len : 0.0;
    }
}

void elsa_mesh_bending_angles(const elsa_topology *t, const double *X, double *beta)
{
    for (int32_t e = 0; e < t->E; e++) {
        int32_t f1 = t->edge_faces[2 * e], f2 = t->edge_faces[2 * e + 1];
        if (f1 < 0 || f2 < 0) {
            beta[e] = NAN;
            continue;
        }
        double n1[3], n2[3], c[3], d[3];
        face_area_vector(t, X, f1, n1);
        face_area_vector(t, X, f2, n2);
        sub3(X + 3 * t->edges[2 * e + 1], X + 3 * t->edges[2 * e], d);
        cross3(n1, n2, c);
        /* atan2 is scale-invariant, so unnormalised vectors need scaling
         * only to put both arguments on the same footing. */
        double s = dot3(c, d) / sqrt(dot3(d, d));
        beta[e] = atan2(s, dot3(n1, n2));
    }
}

double elsa_mesh_volume(const elsa_topology *t, const double *X)
{
    double vol = 0;
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *v = t->faces + 3 * f;
        double c[3];
        cross3(X + 3 * v[1], X + 3 * v[2], c);
        vol += dot3(X + 3 * v[0], c);
    }
    return vol / 6.0;
}

int elsa_mesh_lengths_check(elsa_context *ctx, const elsa_topology *t, const double *L,
                            int32_t *n_bad)
{
    int rc = ELSA_OK;
    int32_t bad = 0;
    for (int32_t e = 0; e < t->E; e++)
        if (!elsa_length_ok(L[e])) {
            if (!bad)
                rc = elsa_error(ctx, ELSA_EINPUT,
                                "edge %d (%d, %d): length %g is outside the lengths elsa takes "
                                "[%g, %g]", e, t->edges[2 * e], t->edges[2 * e + 1], L[e],
                                ELSA_LENGTH_MIN, ELSA_LENGTH_MAX);
            bad++;
        }
    if (bad) {
        if (n_bad)
            *n_bad = bad;
        return rc;
    }
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *fe = t->face_edges + 3 * f;
        for (int k = 0; k < 3; k++) {
            double l = L[fe[k]], others = L[fe[(k + 1) % 3]] + L[fe[(k + 2) % 3]];
            if (l < others)
                continue;
            if (!bad) {
                const int32_t *v = t->faces + 3 * f;
                rc = elsa_error(ctx, ELSA_EINPUT,
                                "face %d (%d %d %d): side %.6g exceeds or equals the sum of the "
                                "other two %.6g by %.3g (%.3g%%): violates the triangle "
                                "inequality", f, v[0], v[1], v[2], l, others, l - others,
                                100.0 * (l - others) / others);
            }
            bad++;
            break;
        }
    }
    if (n_bad)
        *n_bad = bad;
    return rc;
}
