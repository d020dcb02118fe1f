/* elsa mesh (internal): exact intersection tests of two triangles.
 *
 * Triangles are given by corner points (3 doubles each) within the range
 * of mesh/predicates.h; every test is decided by exact orientation
 * predicates, so touching counts as meeting and every answer is that of
 * real arithmetic on the given doubles.  Triangles must be non-degenerate
 * (corners not collinear: elsa_triangle_degenerate is 0) unless stated.
 * Not installed: the public face of these tests is mesh/intersect.h.
 */
#ifndef ELSA_MESH_TRIANGLE_PAIR_INTERNAL_H
#define ELSA_MESH_TRIANGLE_PAIR_INTERNAL_H

/* 1 when the corners a, b, c are collinear (coincident corners included),
 * else 0.  Any triangle. */
int elsa_triangle_degenerate(const double *a, const double *b, const double *c);

/* 1 when the closed triangles (p1, q1, r1) and (p2, q2, r2) have a point in
 * common, else 0.  Non-coplanar pairs by the interval test of Guigue and
 * Devillers (2003) on orientation signs alone, coplanar pairs by 2D
 * orientations in a projection where both stay non-degenerate. */
int elsa_triangles_meet(const double *p1, const double *q1, const double *r1, const double *p2,
                        const double *q2, const double *r2);

/* For triangles (v, a, b) and (v, c, d) that share the corner v: 1 when
 * they have a common point other than v, else 0.  Decided as: the side
 * (c, d) meets (v, a, b) or the side (a, b) meets (v, c, d), which is the
 * same for non-degenerate triangles (the intersection is convex and holds
 * v; a second point of it puts one of its ends on a side opposite v). */
int elsa_triangles_meet_beyond_vertex(const double *v, const double *a, const double *b,
                                      const double *c, const double *d);

/* For triangles (a, b, c) and (a, b, d) (either orientation) that share the
 * side (a, b): 1 when they overlap beyond it, i.e. the four points are
 * coplanar and c and d lie strictly on the same side of the line ab (one
 * face folded flat onto the other), else 0.  Two non-coplanar triangles
 * with a common side meet exactly in that side. */
int elsa_triangles_fold_onto(const double *a, const double *b, const double *c, const double *d);

#endif
