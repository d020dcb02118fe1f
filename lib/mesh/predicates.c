/* elsa mesh: exact orientation predicates (filter, then expansions).
 *
 * An expansion is an array of doubles, ordered by increasing magnitude,
 * whose exact sum is the value it stands for; the components produced here
 * are nonoverlapping (Shewchuk's theorems for two_sum chains and scaling
 * under round-to-nearest-even), so the sign of the value is the sign of the
 * last (largest) component.  Zero components are dropped as they arise; the
 * zero expansion is {0} with length 1.
 *
 * The filters' bounds and two_sum assume every operation rounds once, in
 * double: no x87 extended precision and no contraction of a * b + c into
 * an fma (GCC's default in ISO C mode, the mode elsa builds in); the one
 * fma here is explicit.
 */
#include "mesh/predicates.h"

#include <math.h>

#include "mesh/plane_side_internal.h"

/* Relative error bounds of the filters: Shewchuk's ccwerrboundA and
 * o3derrboundA with epsilon = 2^-53, the same evaluation order as there
 * (differences from one point, 2 x 2 minors, then the last row). */
#define EPS 0x1p-53
#define O2_ERR ((3.0 + 16.0 * EPS) * EPS)
#define O3_ERR ELSA_O3_ERR

/* a + b = s + e exactly, s = fl(a + b) (Knuth). */
static inline void two_sum(double a, double b, double *s, double *e)
{
    double x = a + b, bv = x - a, av = x - bv;
    *s = x;
    *e = (a - av) + (b - bv);
}

/* The rounding error of x = fl(a - b): a - b = x + e exactly. */
static inline double diff_tail(double a, double b, double x)
{
    double bv = a - x, av = x + bv;
    return (a - av) + (bv - b);
}

/* a b = p + e exactly, p = fl(a b); exact while a b does not underflow. */
static inline void two_product(double a, double b, double *p, double *e)
{
    double x = a * b;
    *p = x;
    *e = fma(a, b, -x);
}

/* The next component of e or f in order of magnitude. */
static inline double take_smaller(const double *e, int elen, int *i, const double *f, int flen,
                                  int *j)
{
    if (*j >= flen || (*i < elen && fabs(e[*i]) < fabs(f[*j])))
        return e[(*i)++];
    return f[(*j)++];
}

/* h = e + f (lengths elen, flen >= 1; h holds elen + flen); returns the
 * length of h.  The merged components summed in a two_sum chain. */
static int expansion_sum(const double *e, int elen, const double *f, int flen, double *h)
{
    int i = 0, j = 0, n = 0;
    double q = take_smaller(e, elen, &i, f, flen, &j);
    while (i < elen || j < flen) {
        double s, err;
        two_sum(q, take_smaller(e, elen, &i, f, flen, &j), &s, &err);
        if (err != 0)
            h[n++] = err;
        q = s;
    }
    if (q != 0 || n == 0)
        h[n++] = q;
    return n;
}

/* h = b e (h holds 2 elen); returns the length of h. */
static int expansion_scale(const double *e, int elen, double b, double *h)
{
    int n = 0;
    double q, err;
    two_product(e[0], b, &q, &err);
    if (err != 0)
        h[n++] = err;
    for (int i = 1; i < elen; i++) {
        double p1, p0, s;
        two_product(e[i], b, &p1, &p0);
        two_sum(q, p0, &s, &err);
        if (err != 0)
            h[n++] = err;
        two_sum(p1, s, &q, &err);
        if (err != 0)
            h[n++] = err;
    }
    if (q != 0 || n == 0)
        h[n++] = q;
    return n;
}

/* h = a b - c d exactly (h holds 4); returns the length of h. */
static int product_difference(double a, double b, double c, double d, double h[4])
{
    double x[2], y[2];
    two_product(a, b, &x[1], &x[0]);
    two_product(c, d, &y[1], &y[0]);
    y[0] = -y[0];
    y[1] = -y[1];
    return expansion_sum(x, 2, y, 2, h);
}

static inline int expansion_sign(const double *e, int n)
{
    double top = e[n - 1];
    return (top > 0) - (top < 0);
}

/* h = s (p . m) with m an exact vector of expansions (lengths mn[3], each
 * at most 4) and s = +1 or -1; h holds 24.  Returns the length of h. */
static int dot_expansion(const double p[3], double m[3][4], const int mn[3], double s,
                         double h[24])
{
    double t[3][8], u[16];
    int tn[3];
    for (int k = 0; k < 3; k++)
        tn[k] = expansion_scale(m[k], mn[k], s * p[k], t[k]);
    int un = expansion_sum(t[0], tn[0], t[1], tn[1], u);
    return expansion_sum(u, un, t[2], tn[2], h);
}

/* The exact cross product p x q as three expansions of length <= 4. */
static void cross_expansion(const double p[3], const double q[3], double m[3][4], int mn[3])
{
    mn[0] = product_difference(p[1], q[2], p[2], q[1], m[0]);
    mn[1] = product_difference(p[2], q[0], p[0], q[2], m[1]);
    mn[2] = product_difference(p[0], q[1], p[1], q[0], m[2]);
}

/* det[u, v, w] = u . (v x w) exactly, for doubles u, v, w. */
static int det3_exact(const double u[3], const double v[3], const double w[3])
{
    double m[3][4], h[24];
    int mn[3];
    cross_expansion(v, w, m, mn);
    return expansion_sign(h, dot_expansion(u, m, mn, 1.0, h));
}

/* det[b - a, c - a, d - a] exactly, from the raw coordinates:
 * b.(c x d) - a.(c x d) + d.(a x b) - c.(a x b). */
static int orient3d_exact(const double a[3], const double b[3], const double c[3],
                          const double d[3])
{
    double cd[3][4], ab[3][4], t[4][24], u[48], w[48], h[96];
    int cdn[3], abn[3], tn[4];
    cross_expansion(c, d, cd, cdn);
    cross_expansion(a, b, ab, abn);
    tn[0] = dot_expansion(b, cd, cdn, 1.0, t[0]);
    tn[1] = dot_expansion(a, cd, cdn, -1.0, t[1]);
    tn[2] = dot_expansion(d, ab, abn, 1.0, t[2]);
    tn[3] = dot_expansion(c, ab, abn, -1.0, t[3]);
    int un = expansion_sum(t[0], tn[0], t[1], tn[1], u);
    int wn = expansion_sum(t[2], tn[2], t[3], tn[3], w);
    int hn = expansion_sum(u, un, w, wn, h);
    return expansion_sign(h, hn);
}

int elsa_orient3d(const double a[3], const double b[3], const double c[3], const double d[3])
{
    double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    double wx = d[0] - a[0], wy = d[1] - a[1], wz = d[2] - a[2];
    double m1 = vy * wz, m2 = vz * wy, m3 = vz * wx, m4 = vx * wz, m5 = vx * wy, m6 = vy * wx;
    double det = ux * (m1 - m2) + uy * (m3 - m4) + uz * (m5 - m6);
    double perm = fabs(ux) * (fabs(m1) + fabs(m2)) + fabs(uy) * (fabs(m3) + fabs(m4)) +
                  fabs(uz) * (fabs(m5) + fabs(m6));
    double bound = O3_ERR * perm;
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    /* in range no product underflows, and a difference rounds to 0 only
     * when it is 0: every term of the determinant is exactly 0 */
    if (perm == 0)
        return 0;
    /* differences of nearby coordinates are exact (Sterbenz), and then the
     * determinant of the rounded ones is the determinant */
    double tail = fabs(diff_tail(b[0], a[0], ux)) + fabs(diff_tail(b[1], a[1], uy)) +
                  fabs(diff_tail(b[2], a[2], uz)) + fabs(diff_tail(c[0], a[0], vx)) +
                  fabs(diff_tail(c[1], a[1], vy)) + fabs(diff_tail(c[2], a[2], vz)) +
                  fabs(diff_tail(d[0], a[0], wx)) + fabs(diff_tail(d[1], a[1], wy)) +
                  fabs(diff_tail(d[2], a[2], wz));
    if (tail == 0) {
        const double u[3] = {ux, uy, uz}, v[3] = {vx, vy, vz}, w[3] = {wx, wy, wz};
        return det3_exact(u, v, w);
    }
    return orient3d_exact(a, b, c, d);
}

/* (a.x b.y - a.y b.x) + (b.x c.y - b.y c.x) + (c.x a.y - c.y a.x) exactly. */
static int orient2d_exact(const double a[2], const double b[2], const double c[2])
{
    double ab[4], bc[4], ca[4], u[8], h[12];
    int abn = product_difference(a[0], b[1], a[1], b[0], ab);
    int bcn = product_difference(b[0], c[1], b[1], c[0], bc);
    int can = product_difference(c[0], a[1], c[1], a[0], ca);
    int un = expansion_sum(ab, abn, bc, bcn, u);
    int hn = expansion_sum(u, un, ca, can, h);
    return expansion_sign(h, hn);
}

int elsa_orient2d(const double a[2], const double b[2], const double c[2])
{
    double left = (b[0] - a[0]) * (c[1] - a[1]), right = (b[1] - a[1]) * (c[0] - a[0]);
    double det = left - right, bound = O2_ERR * (fabs(left) + fabs(right));
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    if (left == 0 && right == 0)
        return 0; /* as in elsa_orient3d: both products exactly 0 */
    return orient2d_exact(a, b, c);
}
