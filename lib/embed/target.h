/* elsa embed: embedding a statistical shape -- a mean, a walk along a mode,
 * an in-between, a projection -- made from example meshes.
 *
 * Such targets are rarely realisable: no mesh has exactly those lengths.
 * The plain embedder (embed/embedder.h) then stops at a least-squares
 * compromise of the closure equations and fits the positions to the
 * lengths alone, and on articulated sets both crumple the surface while
 * every number looks fine.  Here the examples decide what is plausible:
 *
 *  1. start: among the candidate starts (the examples nearest in length
 *     space with their own angles -- real meshes, so realisable -- and the
 *     target's own angles, e.g. the circular mean) the one whose angles come
 *     nearest to closing at the target's corner angles (closure energy);
 *  2. solve: the dihedral solve from it, for at most probe_iterations steps
 *     and on while it converges fast (tenfold per step); a solve that
 *     closes (max_rel of the reconstruction <= polish_threshold) is the
 *     realisable branch and is polished and kept when it is plausible;
 *  3. compromise (otherwise, unless the embedder's polish_mode is OFF): an
 *     elastic-shell energy in positions
 *     (embed/polish.h, elsa_embed_polish_shell), the lengths plus bending toward
 *     the target angles, from the best start by that energy among the
 *     reconstruction of the target angles (Lipman et al.'s least squares,
 *     angles that need not close), the solve's reconstruction and the
 *     positions of starts marked shell (a sequence's previous frame); the
 *     first bending weight (shell_weight) is raised tenfold until its
 *     result is plausible (at most to shell_weight_max), then lowered
 *     tenfold per level to shell_weight_min and then 0 (lengths alone),
 *     each level a few steps; the last level whose result is still
 *     plausible is kept; when even the first is not, the compromise is
 *     run again from up to two starts' own positions (nearest first: real
 *     meshes) and the best by the score kept;
 *  4. the result with the better score is returned.
 *
 * Score (stated, in this order): plausible beats implausible; among
 * implausible results fewer new self-intersections, then a smaller
 * `outside`; among plausible ones the smaller per-edge relative RMS length
 * error.  Plausible: outside <= outside_max and no more self-intersecting
 * face pairs than the examples have (mesh/intersect.h).
 * DESIGN.md section 4 gives the measurements behind these choices.
 */
#ifndef ELSA_EMBED_TARGET_H
#define ELSA_EMBED_TARGET_H

#include "embed/embedder.h"
#include "embed/plausibility.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One candidate start: angles, positions, or both. */
typedef struct elsa_embed_start {
    const double *beta; /* E bending angles (NaN on boundary edges); NULL:
                           the positions' own */
    const double *X;    /* V x 3 positions (may be NULL); aligned to the
                           reference when used as a shell start */
    const char *name;   /* for reports ("nearest row s03_p2", "mean angles") */
    int shell;          /* 1: its positions are also a candidate start of the
                           compromise (the previous frame of a sequence);
                           0: its angles only start the solve */
} elsa_embed_start;

typedef struct elsa_embed_target {
    const double *L;       /* E target lengths */
    const double *beta;    /* E target bending angles, NaN on boundary edges:
                              the statistic's own (circular mean, regression
                              on the scores, blend), the shell's bending
                              target; NULL: the chosen start's */
    const double *Xref;    /* V x 3 reference: the result is aligned to it
                              (may be NULL) */
    int32_t n_starts;      /* candidate starts (may be 0) */
    const elsa_embed_start *starts;
    const elsa_embed_bending_range *range; /* the examples' bending range, for
                                        `outside` (NULL: not measured, 0) */
    int64_t example_intersections;   /* the most self-intersecting face pairs
                                        any example has (-1: not measured:
                                        intersections are then not judged) */
} elsa_embed_target;

typedef struct elsa_embed_target_options {
    double outside_margin;   /* radians the range is widened by (0.3) */
    double outside_max;      /* a result bending more than this fraction of
                                its interior edges outside the range is
                                implausible (0.02) */
    int probe_iterations;    /* dihedral steps before the solve must be
                                converging fast to go on (5) */
    double shell_weight;     /* the first bending weight of the compromise
                                (1e-3) */
    double shell_weight_min; /* the last positive one (1e-4); then 0 */
    double shell_weight_max; /* when the first weight's result is not
                                plausible, the weight is raised tenfold up
                                to this (0.1) before it is lowered */
    int shell_iterations;    /* Gauss-Newton steps per level (8) */
    int intersections;       /* count self-intersections (default 1) */
} elsa_embed_target_options;

/* The documented defaults. */
ELSA_API elsa_embed_target_options elsa_embed_target_options_default(void);

/* Embeds target T with embedder emb (its options: the dihedral solve, the
 * polish threshold and alignment) into X (V x 3); res (may be NULL) gets
 * the quality report with the plausibility fields filled (outside,
 * self_intersections, start, compromise, ...).  opts may be NULL.
 * Returns ELSA_OK when a mesh was produced (judge it with
 * elsa_embed_result_usable), ELSA_EUSAGE (T or its lengths missing, a start
 * with neither angles nor positions), ELSA_EINPUT (lengths as
 * elsa_embed_plan_embed refuses them), ELSA_ENUMERIC (a solve broke down),
 * ELSA_ENOMEM. */
ELSA_API int elsa_embed_plan_embed_target(elsa_context *ctx, elsa_embed_plan *emb,
                                          const elsa_embed_target *T,
                                          const elsa_embed_target_options *opts, double *X,
                                          elsa_embed_result *res);

/* Example meshes held for targets made of them (an in-between, a blend):
 * their angles and positions as starts, their bending range, their
 * self-intersections. */
typedef struct elsa_embed_examples {
    int32_t n, E, V;
    double *beta;                /* n x E: the examples' bending angles */
    double *X;                   /* n x 3V: their positions (copied) */
    elsa_embed_start *starts;    /* n: angles and positions */
    elsa_embed_bending_range *range;
    int64_t intersections;       /* the most self-intersecting face pairs of an
                                    example (-1: not counted) */
} elsa_embed_examples;

/* The n >= 1 examples with positions X[k] (V x 3 each, topology t) into
 * *out, freed with elsa_embed_examples_free; intersections 0 leaves them
 * uncounted (-1).  Errors: ELSA_EUSAGE (n < 1), ELSA_EINPUT (a coordinate
 * the intersection test refuses), ELSA_ENOMEM. */
ELSA_API int elsa_embed_examples_alloc(elsa_context *ctx, const elsa_topology *t, int32_t n,
                                       const double *const *X, int intersections,
                                       elsa_embed_examples **out);

/* Frees *x and sets *x = NULL; NULL-safe. */
ELSA_API void elsa_embed_examples_free(elsa_embed_examples **x);

/* T for lengths L, bending targets beta and reference Xref (each may be
 * NULL but L) with x's starts, range and intersections; T points into x. */
ELSA_API void elsa_embed_examples_target(const elsa_embed_examples *x, const double *L,
                                         const double *beta, const double *Xref,
                                         elsa_embed_target *T);

/* Where an embedding went wrong, per face: for face f of positions X (V x
 * 3) against target lengths L (E), values[3f] the largest relative length
 * error |l - L| / L of its edges, values[3f + 1] 1 when one of its edges
 * bends outside range widened by margin (0 without a range), values[3f + 2]
 * 1 when f is in an intersecting face pair (mesh/intersect.h).  values: F x
 * 3.  Errors: ELSA_EINPUT (a coordinate out of the intersection test's
 * range), ELSA_ENOMEM. */
ELSA_API int elsa_embed_face_values(elsa_context *ctx, const elsa_topology *t, const double *X,
                                    const double *L, const elsa_embed_bending_range *range,
                                    double margin, double *values);

#ifdef __cplusplus
}
#endif
#endif
