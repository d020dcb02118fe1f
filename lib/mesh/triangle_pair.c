/* elsa mesh: exact triangle-triangle tests on orientation signs.
 *
 * Notation: O(a, b, c, d) = elsa_orient3d, the side of d against the plane
 * (a, b, c) oriented by (b - a) x (c - a).
 */
#include "mesh/triangle_pair_internal.h"

#include <math.h>

#include "mesh/plane_side_internal.h"
#include "mesh/predicates.h"

typedef const double *point;

/* The axis k whose dropping keeps the triangle (a, b, c) non-degenerate in
 * the coordinates ((k + 1) % 3, (k + 2) % 3), tried in order of the largest
 * normal component first; -1 when the corners are collinear (then every
 * projection is degenerate: the projections' orientations are the exact
 * normal components). */
static int projection_axis(point a, point b, point c)
{
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {fabs(u[1] * w[2] - u[2] * w[1]), fabs(u[2] * w[0] - u[0] * w[2]),
                   fabs(u[0] * w[1] - u[1] * w[0])};
    int order[3] = {0, 1, 2};
    for (int i = 0; i < 2; i++)
        for (int j = i + 1; j < 3; j++)
            if (n[order[j]] > n[order[i]]) {
                int s = order[i];
                order[i] = order[j];
                order[j] = s;
            }
    for (int i = 0; i < 3; i++) {
        int k = order[i], x = (k + 1) % 3, y = (k + 2) % 3;
        double pa[2] = {a[x], a[y]}, pb[2] = {b[x], b[y]}, pc[2] = {c[x], c[y]};
        if (elsa_orient2d(pa, pb, pc) != 0)
            return k;
    }
    return -1;
}

int elsa_triangle_degenerate(const double *a, const double *b, const double *c)
{
    return projection_axis(a, b, c) < 0;
}

static void project(point p, int axis, double out[2])
{
    out[0] = p[(axis + 1) % 3];
    out[1] = p[(axis + 2) % 3];
}

/* ---- in the plane ------------------------------------------------------- */

/* The closed triangle t (orientation s = +-1) holds p. */
static int triangle2_holds(const double t[3][2], int s, const double p[2])
{
    return s * elsa_orient2d(t[0], t[1], p) >= 0 && s * elsa_orient2d(t[1], t[2], p) >= 0 &&
           s * elsa_orient2d(t[2], t[0], p) >= 0;
}

/* The segments pq and rs cross at a point inside both (not at an end). */
static int segments2_cross(const double p[2], const double q[2], const double r[2],
                           const double s[2])
{
    return elsa_orient2d(p, q, r) * elsa_orient2d(p, q, s) < 0 &&
           elsa_orient2d(r, s, p) * elsa_orient2d(r, s, q) < 0;
}

/* The closed segment pq holds x. */
static int segment2_holds(const double p[2], const double q[2], const double x[2])
{
    if (elsa_orient2d(p, q, x) != 0)
        return 0;
    for (int k = 0; k < 2; k++)
        if (x[k] < fmin(p[k], q[k]) || x[k] > fmax(p[k], q[k]))
            return 0;
    return 1;
}

/* Closed triangles a and b meet.  Their intersection, if any, is a convex
 * polygon whose corners are corners of a or b lying in the other, or
 * crossings of two sides; a crossing that is not proper puts a corner on
 * the other's side, so corners and proper crossings decide.  All of it
 * from the 18 sides of corners against the other's sides. */
static int triangles2_meet(const double a[3][2], const double b[3][2])
{
    int sa = elsa_orient2d(a[0], a[1], a[2]), sb = elsa_orient2d(b[0], b[1], b[2]);
    int oa[3][3], ob[3][3]; /* oa[i][j]: corner j of b against side i of a, inside >= 0 */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            oa[i][j] = sa * elsa_orient2d(a[i], a[(i + 1) % 3], b[j]);
            ob[i][j] = sb * elsa_orient2d(b[i], b[(i + 1) % 3], a[j]);
        }
    for (int j = 0; j < 3; j++)
        if ((oa[0][j] >= 0 && oa[1][j] >= 0 && oa[2][j] >= 0) ||
            (ob[0][j] >= 0 && ob[1][j] >= 0 && ob[2][j] >= 0))
            return 1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (oa[i][j] * oa[i][(j + 1) % 3] < 0 && ob[j][i] * ob[j][(i + 1) % 3] < 0)
                return 1;
    return 0;
}

/* The ray from v through r lies in the wedge from v between the rays
 * through p and q (less than a half-plane; s the orientation of v, p, q). */
static int wedge2_holds(const double v[2], const double p[2], const double q[2], int s,
                        const double r[2])
{
    return s * elsa_orient2d(v, p, r) >= 0 && s * elsa_orient2d(v, r, q) >= 0;
}

/* Triangles (v, a, b) and (v, c, d), non-degenerate, in one plane, meet
 * beyond v: near v they are the wedges between their sides from v, and
 * two such wedges share more than v exactly when a side of one lies in
 * the other (the sides of their intersection are sides of theirs). */
static int wedges2_meet(const double v[2], const double a[2], const double b[2],
                        const double c[2], const double d[2])
{
    int s1 = elsa_orient2d(v, a, b), s2 = elsa_orient2d(v, c, d);
    return wedge2_holds(v, a, b, s1, c) || wedge2_holds(v, a, b, s1, d) ||
           wedge2_holds(v, c, d, s2, a) || wedge2_holds(v, c, d, s2, b);
}

/* The closed segment pq meets the closed triangle t: an end inside, a
 * corner of t on the segment, or a proper crossing of a side (the ends of
 * the part of pq inside t are one of these). */
static int segment_triangle2_meet(const double p[2], const double q[2], const double t[3][2])
{
    int s = elsa_orient2d(t[0], t[1], t[2]);
    if (triangle2_holds(t, s, p) || triangle2_holds(t, s, q))
        return 1;
    for (int i = 0; i < 3; i++)
        if (segment2_holds(p, q, t[i]) || segments2_cross(p, q, t[i], t[(i + 1) % 3]))
            return 1;
    return 0;
}

/* ---- in space ----------------------------------------------------------- */

static int one_side(int s0, int s1, int s2)
{
    return s0 == s1 && s1 == s2 && s0 != 0;
}

/* The closed segment pq meets the triangle (a, b, c), given sp = O(a, b, c, p)
 * and sq = O(a, b, c, q).  Off the plane the segment passes it at one point,
 * inside the triangle when the line pq does not have the sides of the
 * triangle on both of its hands. */
static int segment_triangle_meet(point p, point q, int sp, int sq, point a, point b, point c)
{
    if (sp == sq && sp != 0)
        return 0;
    if (sp == 0 && sq == 0) {
        int axis = projection_axis(a, b, c);
        double t[3][2], p2[2], q2[2];
        project(a, axis, t[0]);
        project(b, axis, t[1]);
        project(c, axis, t[2]);
        project(p, axis, p2);
        project(q, axis, q2);
        return segment_triangle2_meet(p2, q2, t);
    }
    int s1 = elsa_orient3d(p, q, a, b), s2 = elsa_orient3d(p, q, b, c);
    int s3 = elsa_orient3d(p, q, c, a);
    return !((s1 > 0 || s2 > 0 || s3 > 0) && (s1 < 0 || s2 < 0 || s3 < 0));
}

/* Coplanar triangles in the projection where the first stays non-degenerate
 * (then so does the second, an affine image in the same plane). */
static int coplanar_meet(const point t1[3], const point t2[3])
{
    int axis = projection_axis(t1[0], t1[1], t1[2]);
    double a[3][2], b[3][2];
    for (int k = 0; k < 3; k++) {
        project(t1[k], axis, a[k]);
        project(t2[k], axis, b[k]);
    }
    return triangles2_meet(a, b);
}

/* For the sides s[3] of a triangle's corners against the other plane (not
 * all zero, not all one nonzero side): the corner *k alone on its side *side,
 * the others on the plane or across it.  Without such a corner two corners
 * share a side and the third is on the plane: that one, counted on the
 * empty side. */
static void lone_corner(const int s[3], int *k, int *side)
{
    for (int i = 0; i < 3; i++)
        if (s[i] != 0 && s[(i + 1) % 3] != s[i] && s[(i + 2) % 3] != s[i]) {
            *k = i;
            *side = s[i];
            return;
        }
    for (int i = 0; i < 3; i++)
        if (s[i] == 0) {
            *k = i;
            *side = -s[(i + 1) % 3];
            return;
        }
}

/* Guigue-Devillers, non-coplanar case.  Each triangle crosses the other's
 * plane in a segment of the line L where the planes meet.  Rotate each
 * triangle so that its lone corner comes first, and flip the other
 * triangle's orientation (swap its last two corners) to put that corner on
 * the positive side.  Then, with d = n1 x n2 along L, the segment of T1 is
 * [j, i] (i on p1q1, j on p1r1), that of T2 is [k, l] (k on p2q2, l on
 * p2r2), and O(p1, q1, p2, q2) <= 0 exactly when k <= i, O(p1, r1, r2, p2)
 * <= 0 exactly when j <= l: both hold when the segments overlap. */
static int crossing_meet(const point t1[3], const int s1[3], const point t2[3], const int s2[3])
{
    int k1, side1, k2, side2;
    lone_corner(s1, &k1, &side1);
    lone_corner(s2, &k2, &side2);
    point p1 = t1[k1], q1 = t1[(k1 + 1) % 3], r1 = t1[(k1 + 2) % 3];
    point p2 = t2[k2], q2 = t2[(k2 + 1) % 3], r2 = t2[(k2 + 2) % 3];
    if (side1 < 0) {
        point x = q2;
        q2 = r2;
        r2 = x;
    }
    if (side2 < 0) {
        point x = q1;
        q1 = r1;
        r1 = x;
    }
    return elsa_orient3d(p1, q1, p2, q2) <= 0 && elsa_orient3d(p1, r1, r2, p2) <= 0;
}

int elsa_triangles_meet(const double *p1, const double *q1, const double *r1, const double *p2,
                        const double *q2, const double *r2)
{
    const point t1[3] = {p1, q1, r1}, t2[3] = {p2, q2, r2};
    int s2[3], s1[3]; /* corners of T2 against T1's plane, of T1 against T2's */
    elsa_plane plane;
    elsa_plane_of(&plane, p1, q1, r1);
    for (int k = 0; k < 3; k++)
        s2[k] = elsa_plane_side(&plane, t2[k]);
    if (one_side(s2[0], s2[1], s2[2]))
        return 0;
    if (s2[0] == 0 && s2[1] == 0 && s2[2] == 0) /* T2 in T1's plane, so one plane */
        return coplanar_meet(t1, t2);
    elsa_plane_of(&plane, p2, q2, r2);
    for (int k = 0; k < 3; k++)
        s1[k] = elsa_plane_side(&plane, t1[k]);
    if (one_side(s1[0], s1[1], s1[2]))
        return 0;
    return crossing_meet(t1, s1, t2, s2);
}

int elsa_triangles_meet_beyond_vertex(const double *v, const double *a, const double *b,
                                      const double *c, const double *d)
{
    /* with c and d strictly on one side of the plane of (v, a, b), every
     * point of (v, c, d) but v is off that plane: they meet only in v */
    elsa_plane plane;
    elsa_plane_of(&plane, v, a, b);
    int sc = elsa_plane_side(&plane, c), sd = elsa_plane_side(&plane, d);
    if (sc == sd && sc != 0)
        return 0;
    if (sc == 0 && sd == 0) {
        int axis = projection_axis(v, a, b);
        double p[5][2];
        const double *q[5] = {v, a, b, c, d};
        for (int k = 0; k < 5; k++)
            project(q[k], axis, p[k]);
        return wedges2_meet(p[0], p[1], p[2], p[3], p[4]);
    }
    if (segment_triangle_meet(c, d, sc, sd, v, a, b))
        return 1;
    elsa_plane_of(&plane, v, c, d);
    int sa = elsa_plane_side(&plane, a), sb = elsa_plane_side(&plane, b);
    return segment_triangle_meet(a, b, sa, sb, v, c, d);
}

int elsa_triangles_fold_onto(const double *a, const double *b, const double *c, const double *d)
{
    if (elsa_orient3d(a, b, c, d) != 0)
        return 0;
    int axis = projection_axis(a, b, c);
    if (axis < 0)
        return 0;
    double pa[2], pb[2], pc[2], pd[2];
    project(a, axis, pa);
    project(b, axis, pb);
    project(c, axis, pc);
    project(d, axis, pd);
    return elsa_orient2d(pa, pb, pc) == elsa_orient2d(pa, pb, pd);
}
