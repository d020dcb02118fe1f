/* elsa interp: lengths that leave the triangle inequalities, clamped back.
 *
 * Extrapolated combinations (negative weights) can give a face whose
 * longest side is as long as the other two together, or a length <= 0.
 * elsa refuses such targets by default (elsa_mesh_lengths_check names the
 * first bad face); on request it clamps them:
 *   - a length that is not positive (or NaN) becomes margin x the mean of
 *     the positive lengths;
 *   - in a face whose longest side c is not below (1 - margin) (a + b) (a, b
 *     the other two), c is shortened to max(b, (1 - margin)(a + b)), b the
 *     middle side -- just inside the inequality, never below the middle
 *     side, so no length falls below the shortest one and passes over the
 *     faces (a shortened side can spoil a neighbouring face) terminate.
 * Only lengths are changed, never increased; faces that satisfy the
 * inequalities with room to spare are left exactly as they were.
 */
#ifndef ELSA_INTERP_CLAMP_H
#define ELSA_INTERP_CLAMP_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_clamp_report {
    int32_t bad_faces;      /* faces violating the strict inequalities before */
    int32_t first_bad_face; /* the first of them, -1 if none */
    int32_t nonpositive;    /* lengths <= 0 or NaN that were raised */
    int32_t clamped_faces;  /* distinct faces whose longest side was shortened */
    int32_t clamped_edges;  /* distinct edges shortened */
    int passes;             /* passes over the faces */
} elsa_clamp_report;

/* Clamps L (E, in/out) for topology t with the given margin (0 < margin <
 * 0.5; 1e-3 is elsa interp's default).  report may be NULL.  Returns
 * ELSA_OK (L then passes elsa_mesh_lengths_check), ELSA_EUSAGE for a bad
 * margin, ELSA_EINPUT when no length is positive or the passes do not settle
 * (more than 1000), ELSA_ENOMEM. */
ELSA_API int elsa_interp_clamp(elsa_context *ctx, const elsa_topology *t, double *L,
                               double margin, elsa_clamp_report *report);

#ifdef __cplusplus
}
#endif
#endif
