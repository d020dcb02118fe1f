/* elsa mesh (internal): the side of points against one plane, with the
 * filter's work on the plane done once.
 *
 * For many points q against the plane through o, a, b, elsa_orient3d(o, a,
 * b, q) computes the same 2 x 2 minors every time.  plane_of keeps them
 * (the normal n = (a - o) x (b - o) as rounded, and the sums of the
 * magnitudes of its products); plane_side then needs a dot product and its
 * bound, the evaluation and bound of elsa_orient3d's filter expanded along
 * the row q - o, and falls back to elsa_orient3d where the filter cannot
 * decide.  Not installed.
 */
#ifndef ELSA_MESH_PLANE_SIDE_INTERNAL_H
#define ELSA_MESH_PLANE_SIDE_INTERNAL_H

#include <math.h>

#include "mesh/predicates.h"

/* The relative bound of the orient3d filter: Shewchuk's o3derrboundA,
 * (7 + 56 eps) eps with eps = 2^-53. */
#define ELSA_O3_ERR ((7.0 + 56.0 * 0x1p-53) * 0x1p-53)

typedef struct elsa_plane {
    const double *o, *a, *b;
    double n[3];  /* (a - o) x (b - o), rounded */
    double m[3];  /* |products| of each component of n, summed */
} elsa_plane;

static inline void elsa_plane_of(elsa_plane *p, const double *o, const double *a,
                                 const double *b)
{
    double ux = a[0] - o[0], uy = a[1] - o[1], uz = a[2] - o[2];
    double vx = b[0] - o[0], vy = b[1] - o[1], vz = b[2] - o[2];
    double p1 = uy * vz, p2 = uz * vy, p3 = uz * vx, p4 = ux * vz, p5 = ux * vy, p6 = uy * vx;
    p->o = o;
    p->a = a;
    p->b = b;
    p->n[0] = p1 - p2;
    p->n[1] = p3 - p4;
    p->n[2] = p5 - p6;
    p->m[0] = fabs(p1) + fabs(p2);
    p->m[1] = fabs(p3) + fabs(p4);
    p->m[2] = fabs(p5) + fabs(p6);
}

/* elsa_orient3d(p->o, p->a, p->b, q), exactly. */
static inline int elsa_plane_side(const elsa_plane *p, const double *q)
{
    double wx = q[0] - p->o[0], wy = q[1] - p->o[1], wz = q[2] - p->o[2];
    double det = wx * p->n[0] + wy * p->n[1] + wz * p->n[2];
    double bound = ELSA_O3_ERR * (fabs(wx) * p->m[0] + fabs(wy) * p->m[1] + fabs(wz) * p->m[2]);
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    return elsa_orient3d(p->o, p->a, p->b, q);
}

#endif
