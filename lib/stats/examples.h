/* elsa stats: the examples behind a statistical shape -- the selected rows
 * of a store that a mean, a walk, a projection or an expression is made
 * from, in the form the embedder judges and starts a target with
 * (embed/target.h):
 *   - the range of their bending angles (embed/plausibility.h), for the
 *     `outside` measure;
 *   - the per-edge minimum and maximum of their lengths;
 *   - the most self-intersecting face pairs any of them has
 *     (mesh/intersect.h): real scans touch themselves (fingers of a fist),
 *     so a result is damaged only beyond that;
 *   - per target, the k rows nearest in length space with their own angles
 *     and positions, the candidate starts.
 * One pass over the rows' bending angles, lengths and positions at
 * elsa_stats_examples_alloc; one pass over the lengths per target.
 */
#ifndef ELSA_STATS_EXAMPLES_H
#define ELSA_STATS_EXAMPLES_H

#include "embed/target.h"
#include "stats/selection.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Candidate starts kept per target by default. */
#define ELSA_STATS_EXAMPLE_STARTS 3

typedef struct elsa_stats_examples {
    int32_t E, V;
    int64_t n;                   /* rows */
    int64_t *rows;               /* n store rows */
    elsa_embed_bending_range *range; /* of the rows' bending angles */
    double *length_min, *length_max; /* E */
    int64_t intersections;       /* the most self-intersecting face pairs of a
                                    row (-1: not counted) */
    int32_t k;                   /* starts per target (<= n) */
    /* the nearest rows of the last elsa_stats_examples_target call */
    int64_t *near;               /* k store rows, nearest first */
    double *near_distance;       /* k: Euclidean length distance */
    double *near_beta, *near_X;  /* k x E, k x 3V */
    char *near_name;             /* k x ELSA_STORE_STRING_MAX */
    elsa_embed_start *starts;    /* k, pointing into the above */
} elsa_stats_examples;

/* The examples of selection sel of store s into *out, freed with
 * elsa_stats_examples_free.  k starts per target (0: the default; at most
 * sel->n); intersections 1 counts the rows' self-intersections (a pass over
 * the positions), 0 leaves them unjudged (-1).  Errors: ELSA_EUSAGE (k < 0,
 * an empty selection), the store's read errors (ELSA_EINPUT for damaged
 * data), ELSA_ENOMEM. */
ELSA_API int elsa_stats_examples_alloc(elsa_context *ctx, const elsa_store *s,
                                       const elsa_stats_selection *sel, int32_t k,
                                       int intersections, elsa_stats_examples **out);

/* Frees *x and sets *x = NULL; NULL-safe. */
ELSA_API void elsa_stats_examples_free(elsa_stats_examples **x);

/* Fills T for target lengths L (E) with bending targets beta (E, may be
 * NULL) and reference Xref (V x 3, may be NULL): the k rows nearest L
 * become the starts (read from s, kept in x until the next call), the range
 * and the intersections come from x.  T points into x and the caller's
 * arrays.  Errors: the store's read errors, ELSA_ENOMEM. */
ELSA_API int elsa_stats_examples_target(elsa_context *ctx, elsa_stats_examples *x,
                                        const elsa_store *s, const double *L,
                                        const double *beta, const double *Xref,
                                        elsa_embed_target *T);

/* Raises lengths of L (E) that are not positive to the examples' shortest
 * length of that edge (an extrapolated walk or expression can drive a
 * length below zero; the triangle-inequality clamp then works from a length
 * some example had).  Returns how many were raised. */
ELSA_API int32_t elsa_stats_examples_floor(const elsa_stats_examples *x, double *L);

#ifdef __cplusplus
}
#endif
#endif
