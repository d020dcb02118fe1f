/* elsa embed: position-space polish -- Levenberg-Marquardt on the vertex
 * positions minimising the relative edge-length error
 *
 *   f(x) = sum_e ((|x_b - x_a| - L_e) / L_e)^2 + lambda sum_v |x_v - x0_v|^2 / Lbar^2
 *
 * started from x0 (the reconstruction, or any mesh).  The rigid motions
 * (and the flexes of open meshes) are left to the Levenberg damping, so
 * every step is the near-minimum-norm step and the mesh moves no further
 * than its lengths demand; the optional proximal term (lambda) pulls it
 * back towards x0 as well, at the price of a bias.  This is also "the floor" of DESIGN.md
 * section 4: the best fit of positions to target lengths from a given start.
 * Sparse normal equations (3V x 3V, pattern of the vertex adjacency) by
 * CHOLMOD, analysed once per topology.
 */
#ifndef ELSA_EMBED_POLISH_H
#define ELSA_EMBED_POLISH_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_embed_polish_options {
    int max_iterations;  /* accepted steps at most (default 30) */
    double stall_tol;    /* stop when f falls by less than this fraction over
                            stall_window accepted steps (0.1) */
    int stall_window;    /* 3 (more than 15 counts as 15; 0 = off) */
    double lambda;       /* proximal weight (default 0) */
    double max_rel_target; /* stop once max_e |l_e - L_e| / L_e is at most this
                              (default 0: never) */
    double bending;        /* w of the bending term of elsa_embed_polish_shell (0) */
} elsa_embed_polish_options;

/* The documented defaults. */
ELSA_API elsa_embed_polish_options elsa_embed_polish_options_default(void);

typedef struct elsa_embed_polish_report {
    double objective_initial, objective; /* f at start and end */
    int iterations, factorizations;
    double seconds;
} elsa_embed_polish_report;

typedef struct elsa_embed_polisher elsa_embed_polisher;

/* Analyses topology t (kept by reference, must outlive p) into *out, freed
 * by the caller with elsa_embed_polisher_free.  Errors: ELSA_ENOMEM,
 * ELSA_ENUMERIC (CHOLMOD's analysis). */
ELSA_API int elsa_embed_polisher_alloc(elsa_context *ctx, const elsa_topology *t,
                                       elsa_embed_polisher **out);

/* Frees *p, sets *p = NULL; NULL-safe. */
ELSA_API void elsa_embed_polisher_free(elsa_embed_polisher **p);

/* Polishes X (V x 3, in/out) towards lengths L (E, positive).  opts and
 * report may be NULL.  Returns ELSA_OK (X improved or unchanged) or an
 * error from CHOLMOD / memory. */
ELSA_API int elsa_embed_polish(elsa_context *ctx, elsa_embed_polisher *p, const double *L,
                               double *X, const elsa_embed_polish_options *opts,
                               elsa_embed_polish_report *report);

/* As elsa_embed_polish with a bending term toward target angles beta (E, NaN on
 * boundary edges and where no target is wanted), the discrete shells'
 * energy:
 *   f(x) += sum_e w c_e (beta_e(x) - beta_e)^2,  c_e = L_e^2 / (A1 + A2)
 * (w = opts->bending, A1, A2 the areas of e's faces at the target lengths,
 * the difference taken on the circle).  Where the lengths cannot all be
 * met, it keeps the surface bent as the targets say instead of letting it
 * crumple into whatever fits the lengths best.  Errors as elsa_embed_polish. */
ELSA_API int elsa_embed_polish_shell(elsa_context *ctx, elsa_embed_polisher *p, const double *L,
                                     const double *beta, double *X,
                                     const elsa_embed_polish_options *opts,
                                     elsa_embed_polish_report *report);

/* The objective f of elsa_embed_polish_shell (beta and opts->bending; without
 * them, of elsa_embed_polish) at X, without the proximal term and without
 * changing X.  A cheap score for choosing among starts. */
ELSA_API double elsa_embed_polish_objective(elsa_embed_polisher *p, const double *L,
                                            const double *beta, const double *X,
                                            const elsa_embed_polish_options *opts);

#ifdef __cplusplus
}
#endif
#endif
