/* elsa stats: is a length vector a shape point, and how far outside is it?
 *
 * Walking along a mode or adding an expression difference can leave the
 * valid set: a length outside [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX]
 * (mesh/geometry.h; so also <= 0 or not finite), or a face whose longest side c
 * is not shorter than the sum a + b of the other two.  The report says how
 * far: the smallest length, and the worst face's excess (c - (a + b)) /
 * (a + b) (> 0 outside, <= 0 inside; the margin of the tightest face).
 * The remedies offered by the commands are
 *   fail   (default) refuse with the report;
 *   clamp  elsa_interp_clamp (interp/clamp.h): the bad faces' longest sides
 *          shortened to just inside;
 *   shrink L = base + t (target - base) with t = 1, 1/2, 1/4, ... the first
 *          that is valid (base must be valid: the mean, the `from` shape).
 */
#ifndef ELSA_STATS_VALIDITY_H
#define ELSA_STATS_VALIDITY_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_stats_validity {
    int valid;               /* 1 when every length is in range and every face strict */
    int32_t nonpositive;     /* lengths out of range: <= 0, not finite, or beyond
                                [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX] */
    int32_t first_nonpositive; /* the first such edge, -1 if none */
    double min_length;       /* the smallest length */
    int32_t bad_faces;       /* faces violating the strict triangle inequality */
    int32_t worst_face;      /* the face of largest excess (-1 when F == 0) */
    double worst_excess;     /* its (c - (a + b)) / (a + b) */
} elsa_stats_validity;

/* Checks L (E) for topology t.  Faces with a non-positive side count as bad
 * with excess +inf. */
ELSA_API void elsa_stats_validity_check(const elsa_topology *t, const double *L,
                                        elsa_stats_validity *v);

/* A one-line description: "valid (tightest face 12: margin 3.2%)" or
 * "2 lengths outside [1e-30, 1e+30] (smallest -0.013, first at edge 5); 7 faces violate the triangle
 * inequality, worst face 12 by 4.1% of the sum of its other sides". */
ELSA_API void elsa_stats_validity_text(const elsa_stats_validity *v, char *buf, size_t size);

/* Shrinks the step from base to target (both E) until valid: writes
 * base + t (target - base) into L for the largest t = 2^-j, j = 0..max_halvings,
 * that passes; *step receives that t.  Errors: ELSA_EINPUT base itself
 * invalid, or no t down to 2^-max_halvings works. */
ELSA_API int elsa_stats_shrink(elsa_context *ctx, const elsa_topology *t, const double *base,
                               const double *target, int max_halvings, double *L,
                               double *step);

/* What to do with lengths outside the valid set. */
enum elsa_stats_fix {
    ELSA_STATS_FIX_FAIL = 0,   /* refuse (the default) */
    ELSA_STATS_FIX_CLAMP = 1,  /* elsa_interp_clamp, after raising lengths that
                                  are not positive to the floor */
    ELSA_STATS_FIX_SHRINK = 2  /* elsa_stats_shrink from base */
};

/* Brings L (E, in/out) into the valid set as fix (enum elsa_stats_fix)
 * says: base (E, valid; needed for SHRINK, else may be NULL), floor (E, may
 * be NULL; CLAMP raises a length that is not positive to floor[e], e.g. the
 * shortest length the examples have there, before the faces are clamped; a
 * length with no positive floor becomes the clamp's margin times the mean).
 * note (note_size bytes) receives what was done, "" when L was valid.
 * Errors: ELSA_EINPUT "the lengths leave the valid set: <report>" under
 * FAIL, or when clamping or shrinking cannot help (the reason); ELSA_EUSAGE
 * an unknown fix or SHRINK without base; ELSA_ENOMEM. */
ELSA_API int elsa_stats_fix_lengths(elsa_context *ctx, const elsa_topology *t, const double *base,
                                    const double *floor, double *L, int fix, char *note,
                                    size_t note_size);

#ifdef __cplusplus
}
#endif
#endif
