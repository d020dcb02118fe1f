/* elsa mesh: exact orientation predicates on double coordinates.
 *
 * Each predicate returns the exact sign (-1, 0 or +1) of a determinant of
 * its double inputs, as if computed with real numbers.  A floating-point
 * evaluation with an error bound from the magnitudes of its own terms (a
 * semi-static filter after Shewchuk, "Adaptive Precision Floating-Point
 * Arithmetic and Fast Robust Geometric Predicates", 1997) decides almost
 * every call; the rest are evaluated exactly with floating-point expansions:
 * sums of doubles built by the error-free transformations two_sum and
 * two_product (the latter through fma).  Expansions need no allocation and
 * no library, and the exact path costs a few hundred flops; an arbitrary
 * precision library (GMP's mpq) would be exact too but allocates on every
 * call, which the flat regions of real meshes (exactly coplanar faces, where
 * no filter can decide) would pay on every pair.  The tests check these
 * predicates against GMP.
 *
 * Range: exact when every coordinate is 0 or has a magnitude in
 * [ELSA_PREDICATE_MIN, ELSA_PREDICATE_MAX] = [2^-200, 2^200] (about 6e-61 to
 * 1.6e60): inside it no product of three coordinates or differences
 * underflows or overflows.  Outside it (or for NaN and inf) the sign may be
 * wrong; callers check their input (elsa_mesh_self_intersections does).
 * Rounding must be IEEE round-to-nearest, as on every platform elsa builds on.
 */
#ifndef ELSA_MESH_PREDICATES_H
#define ELSA_MESH_PREDICATES_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ELSA_PREDICATE_MIN 0x1p-200
#define ELSA_PREDICATE_MAX 0x1p200

/* Sign of det[b - a, c - a, d - a] = ((b - a) x (c - a)) . (d - a): +1 when
 * d lies on the side of the plane through a, b, c that the normal
 * (b - a) x (c - a) points to (a, b, c counter-clockwise seen from d), -1 on
 * the other side, 0 when the four points are coplanar.  Note the sign is the
 * opposite of Shewchuk's orient3d.  Points are 3 doubles each. */
ELSA_API int elsa_orient3d(const double a[3], const double b[3], const double c[3],
                           const double d[3]);

/* Sign of (b - a) x (c - a) in the plane: +1 when a, b, c turn
 * counter-clockwise, -1 clockwise, 0 when collinear.  Points are 2 doubles
 * each (x, y). */
ELSA_API int elsa_orient2d(const double a[2], const double b[2], const double c[2]);

/* 1 when the range of the predicates holds x exactly (0, or a finite
 * magnitude in [ELSA_PREDICATE_MIN, ELSA_PREDICATE_MAX]), else 0. */
static inline int elsa_predicate_in_range(double x)
{
    double m = x < 0 ? -x : x;
    return m == 0 || (m >= ELSA_PREDICATE_MIN && m <= ELSA_PREDICATE_MAX);
}

#ifdef __cplusplus
}
#endif
#endif
