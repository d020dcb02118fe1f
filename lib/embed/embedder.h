/* elsa embed: the embedder -- any edge-length vector back to a mesh.
 *
 *   1. dihedral solve: bending angles closing every vertex figure for the
 *      corner angles of the target lengths (embed/dihedral.h);
 *   2. reconstruction: frames, then positions (embed/reconstruct.h);
 *   3. rigid alignment to the reference mesh (the initial guess), if given;
 *   4. polish (by default when the lengths are not met to 1e-3): a few
 *      Levenberg-Marquardt steps on the positions (embed/polish.h).
 *
 * An elsa_embed_plan analyses a topology once (CHOLMOD symbolic analyses, the
 * position Laplacian's factorization) and embeds any number of length
 * vectors.  Not thread-safe: use one embedder per thread.
 *
 * Quality (DESIGN.md section 4), for final lengths l against targets L:
 *   rms_rel      = sqrt(sum_e (l_e - L_e)^2) / sum_e L_e
 *   max_rel      = max_e |l_e - L_e| / L_e
 *   rms_rel_edge = sqrt(mean_e ((l_e - L_e) / L_e)^2)
 *   closure energy of the dihedral solve; flipped (folded) faces against the
 *   initial guess.
 */
#ifndef ELSA_EMBED_EMBEDDER_H
#define ELSA_EMBED_EMBEDDER_H

#include "embed/dihedral.h"
#include "embed/polish.h"
#include "embed/repair.h"
#include "embed/reconstruct.h"

#ifdef __cplusplus
extern "C" {
#endif

enum elsa_embed_polish_mode {
    ELSA_POLISH_AUTO = 0, /* polish when max_rel > polish_threshold (default) */
    ELSA_POLISH_ON = 1,
    ELSA_POLISH_OFF = 2
};

typedef struct elsa_embed_options {
    elsa_embed_dihedral_options dihedral; /* see embed/dihedral.h */
    elsa_embed_polish_options polish;     /* see embed/polish.h; here max_rel_target
                                       defaults to 1e-4 (a tenth of
                                       polish_threshold) */
    int polish_mode;                      /* enum elsa_embed_polish_mode, default AUTO */
    double polish_threshold;        /* AUTO polishes when max_rel exceeds this
                                       (1e-3: below, the polish of a least-
                                       squares compromise on a near-singular
                                       mesh crawls, for a gain no target
                                       needs) */
    double retry_threshold;         /* when the polished result still misses an
                                       edge by more than this (0.01) and a
                                       reference is given, the reference is
                                       polished too and the better fit (per-edge
                                       rms) kept: a locally wrong initial guess
                                       (averaged angles in a crumpled region)
                                       can fold what the reference does not;
                                       0 = never */
    int repair_rounds;              /* after a dihedral solve that stopped above
                                       dihedral.energy_tol, up to this many local
                                       repairs (embed/repair.h), each solved
                                       again and kept when it cuts the closure
                                       energy tenfold; a repair not kept is
                                       tried once more on a wider patch (2
                                       rings + 1, a hundredth of hot_fraction;
                                       a round too) before they end (default
                                       0: off -- for
                                       targets known to be realisable, such as a
                                       mesh's own lengths from a noisy guess; a
                                       least-squares compromise only pays for
                                       the extra solve) */
    elsa_embed_repair_options repair; /* see embed/repair.h */
    int align;                      /* align rigidly to the reference (default 1) */
    int check_lengths;              /* refuse lengths violating triangle
                                       inequalities (default 1) */
} elsa_embed_options;

/* The documented defaults. */
ELSA_API elsa_embed_options elsa_embed_options_default(void);

typedef struct elsa_embed_result {
    elsa_embed_dihedral_report dihedral; /* the first dihedral solve's report; its
                                      time_to thresholds include those first
                                      reached by a kept repair (timed from the
                                      first solve's start) */
    elsa_embed_reconstruct_report reconstruct;
    elsa_embed_polish_report polish;
    double closure_energy;       /* closure energy after the dihedral solve */
    double closure_energy_final; /* closure energy of the output mesh's bending
                                    angles with the target corner angles */
    double rms_rel, max_rel, rms_rel_edge; /* final quality */
    int32_t max_rel_edge;        /* edge attaining max_rel */
    double rms_rel_unpolished, max_rel_unpolished; /* before the polish */
    int32_t flipped;             /* faces folded over against the initial guess: an
                                    edge's bending angle moved by more than pi/2 */
    double align_rms;            /* RMS distance to the reference after alignment (-1: none) */
    int polished;                /* the polish ran */
    int polish_from_reference;   /* the reconstruction fitted the target lengths
                                    poorly (per-edge rms above polish_threshold)
                                    and worse than half as well as the reference,
                                    so the polish started from the reference
                                    (targets far from realisable), or a second
                                    polish from the reference fitted better
                                    (retry_threshold) */
    int polish_retried;          /* that second polish from the reference ran */
    int converged;               /* the dihedral solve converged (see dihedral.h) */
    int repairs;                 /* repairs kept (repair_rounds) */
    int repair_iterations, repair_factorizations; /* of their solves, kept or not */
    double closure_energy_unrepaired; /* after the first dihedral solve */
    double seconds_analysis;          /* one-time analysis at elsa_embed_plan_alloc */
    double seconds_dihedral, seconds_frames, seconds_positions, seconds_polish, seconds_total;
    double seconds_repair;       /* of the repairs (inside seconds_dihedral) */
    /* Plausibility (embed/target.h; elsewhere not measured: outside and
     * self_intersections -1, plausible 1) */
    double outside;              /* fraction of interior edges bent outside the
                                    examples' range (embed/plausibility.h) */
    int32_t outside_edges;       /* how many */
    double outside_max;          /* the bound it was judged by */
    int64_t self_intersections;  /* intersecting face pairs (mesh/intersect.h) */
    int64_t example_intersections; /* the most any example has (-1: not known) */
    int plausible;               /* outside and self-intersections within bounds */
    int start;                   /* the candidate start used; -1: the target's
                                    own angles */
    double start_energy;         /* its closure energy at the target corners */
    int compromise;              /* the elastic-shell compromise made the result */
    double bending_weight;       /* its last bending weight kept (0: lengths
                                    alone) */
    int shell_iterations;        /* its Gauss-Newton steps, all levels */
    double seconds_compromise;   /* of the compromise */
} elsa_embed_result;

/* Edge-length misses above this fraction mean no realisation of the
 * targets: a result that misses an edge by more is not usable. */
#define ELSA_EMBED_MAX_REL_USABLE 0.5

typedef struct elsa_embed_plan elsa_embed_plan;

/* Analyses topology t (kept by reference: it must outlive the embedder)
 * into *out, freed by the caller with elsa_embed_plan_free.  opts may be
 * NULL.  Errors: ELSA_EINPUT (no interior edges), ELSA_ENOMEM,
 * ELSA_ENUMERIC. */
ELSA_API int elsa_embed_plan_alloc(elsa_context *ctx, const elsa_topology *t,
                                   const elsa_embed_options *opts, elsa_embed_plan **out);

/* Frees *emb, sets *emb = NULL; NULL-safe. */
ELSA_API void elsa_embed_plan_free(elsa_embed_plan **emb);

/* Replaces the options used by later embeddings. */
ELSA_API void elsa_embed_plan_set_options(elsa_embed_plan *emb, const elsa_embed_options *opts);

/* Embeds target lengths L (E).
 *   beta  (E, in/out, may be NULL): the initial bending angles (NaN entries
 *         and boundary edges ignored); on return the bending angles of the
 *         output mesh (NaN on boundary edges).  NULL
 *         means: the reference's angles if Xref is given, else all zero.
 *   Xref  (V x 3, may be NULL): the reference (initial-guess) mesh -- the
 *         result is aligned to it.
 *   X     (V x 3, out): the embedded positions.
 *   res   (may be NULL): diagnostics.
 * Returns ELSA_OK when a mesh was produced (check res->converged and the
 * errors), ELSA_EINPUT for lengths outside [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX] or that
 * violate a triangle inequality (message names the edge or face; see
 * check_lengths), ELSA_ENUMERIC when a solve broke down, ELSA_ENOMEM (the
 * polisher is analysed at the first polish; repairs), ELSA_EUSAGE when
 * L-BFGS is asked of a build without liblbfgs. */
ELSA_API int elsa_embed_plan_embed(elsa_context *ctx, elsa_embed_plan *emb, const double *L,
                                   double *beta, const double *Xref, double *X,
                                   elsa_embed_result *res);

/* One-shot: analyse t, embed once, free.  Errors: those of
 * elsa_embed_plan_alloc and elsa_embed_plan_embed. */
ELSA_API int elsa_embed(elsa_context *ctx, const elsa_topology *t, const double *L,
                        double *beta, const double *Xref, const elsa_embed_options *opts,
                        double *X, elsa_embed_result *res);

/* Whether an embedding is usable: the dihedral solve converged, no edge
 * misses its target by more than ELSA_EMBED_MAX_REL_USABLE, and the result
 * is plausible (when measured).  why (size bytes, may be NULL) receives the
 * first reason it is not, one line naming the measure and its value, or
 * "usable". */
ELSA_API int elsa_embed_result_usable(const elsa_embed_result *r, char *why, size_t size);

/* Length errors of positions X against targets L (section 4 measures);
 * any output pointer may be NULL. */
ELSA_API void elsa_embed_length_errors(const elsa_topology *t, const double *X, const double *L,
                                       double *rms_rel, double *max_rel, double *rms_rel_edge,
                                       int32_t *max_rel_edge);

/* Faces with an edge whose bending angle in beta differs from guess by more
 * than pi/2 (on the circle): triangles folded over relative to the guess. */
ELSA_API int32_t elsa_embed_folded_faces(const elsa_topology *t, const double *guess,
                                         const double *beta);

/* Faces of X whose normal points against the same face of Xref. */
ELSA_API int32_t elsa_embed_flipped_faces(const elsa_topology *t, const double *X,
                                          const double *Xref);

#ifdef __cplusplus
}
#endif
#endif
