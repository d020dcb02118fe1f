/* elsa embed: the dihedral solve -- bending angles that close every vertex
 * figure for given corner angles (from the target lengths).
 *
 * Unknowns: the bending angles of interior edges.  Residuals: 3 per interior
 * vertex (embed/closure.h) and, on meshes with holes or handles, 6 per
 * non-contractible loop (the rotation and translation of its holonomy,
 * embed/holonomy.h), without which closed vertex figures can still leave a
 * torn or twisted mesh.  The energy minimised is the sum of both; on a disk
 * or a sphere there are no loops and it is the paper's closure energy.
 * Two methods:
 *  - Gauss-Newton / Levenberg-Marquardt on the sparse normal equations
 *    J^T J + mu I, factorized by CHOLMOD (symbolic analysis once per
 *    topology, numeric factorization per iteration), steps accepted by the
 *    gain ratio with Nielsen's damping update.  mu stays tiny near a solution,
 *    so for open or flexible meshes (where the lengths leave a family of
 *    solutions) every step is the minimum-norm Gauss-Newton step and the
 *    result is the solution reached nearest the initial guess.
 *  - The paper's baseline: L-BFGS (liblbfgs) on the closure energy with its
 *    analytic gradient, for comparison in benchmarks.
 *
 * Sizes: theta F x 3 corner angles (elsa_mesh_corner_angles of the target
 * lengths), beta E (boundary entries are ignored and returned as NaN).
 */
#ifndef ELSA_EMBED_DIHEDRAL_H
#define ELSA_EMBED_DIHEDRAL_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

enum elsa_embed_dihedral_method { ELSA_DIHEDRAL_GAUSS_NEWTON = 0, ELSA_DIHEDRAL_LBFGS = 1 };

/* Why an iteration stopped. */
enum elsa_embed_stop_reason {
    ELSA_STOP_ENERGY = 0,     /* energy <= energy_tol: converged */
    ELSA_STOP_STEP = 1,       /* step below step_tol: a stationary point */
    ELSA_STOP_STALL = 2,      /* relative energy decrease below stall_tol */
    ELSA_STOP_ITERATIONS = 3, /* max_iterations reached: not converged */
    ELSA_STOP_TIME = 4,       /* max_seconds reached: not converged */
    ELSA_STOP_FAILED = 5      /* no acceptable step (damping exhausted) */
};

typedef struct elsa_embed_dihedral_options {
    int method;          /* ELSA_DIHEDRAL_GAUSS_NEWTON (default) or _LBFGS */
    int max_iterations;  /* default 100 (Gauss-Newton); L-BFGS uses 50 x this */
    double energy_tol;   /* stop when the closure energy <= this (1e-24) */
    double step_tol;     /* stop when max |step| <= this, radians (1e-13) */
    double stall_tol;    /* stop when the energy falls by less than this
                            fraction over stall_window accepted steps (0.2) */
    int stall_window;    /* steps of that window (5; more than 63 counts as 63; 0 = off) */
    double max_seconds;  /* wall-clock limit, 0 = none (default 0) */
    int lbfgs_memory;    /* L-BFGS history length (10, as SciPy's default) */
    double initial_damping; /* mu at the start, relative to the largest
                            diagonal entry of J^T J (1e-3): damped first steps
                            keep near-flexible meshes in the basin of their
                            guess; mu falls 10x per excellent step */
    int max_chord;       /* steps that may reuse one factorization with a
                            fresh gradient (3; 0 = a factorization per step) */
    double chord_ratio;  /* such a step is kept when it cuts the energy to
                            below this fraction (0.5) */
    int backtracks;      /* a rejected step is halved up to this many times
                            (2; 0 = off), each try one energy evaluation, and
                            kept on sufficient decrease; the damping then
                            grows as after a rejection */
} elsa_embed_dihedral_options;

/* The documented defaults. */
ELSA_API elsa_embed_dihedral_options elsa_embed_dihedral_options_default(void);

#define ELSA_DECADES 31

typedef struct elsa_embed_dihedral_report {
    double energy_initial;  /* energy at the initial guess */
    double energy;          /* energy at the result: vertex closure plus
                               holonomy */
    double holonomy;        /* the loops' part of energy (0 without loops) */
    int loops;              /* holonomy loops of the topology */
    int iterations;         /* accepted steps (L-BFGS: iterations) */
    int evaluations;        /* energy evaluations */
    int factorizations;     /* numeric Cholesky factorizations */
    int halvings;           /* accepted steps that were halved first */
    int stop;               /* enum elsa_embed_stop_reason */
    int converged;          /* a stationary point or the energy tolerance was
                               reached (stop ENERGY, STEP or STALL).  With
                               energy > 1e-12 the result is a least-squares
                               compromise: the targets are not realisable, or
                               the mesh is nearly flat (near-singular J) and
                               the solve crawls -- judge it by the energy and
                               the edge-length errors, not by this flag */
    double seconds;         /* wall time of the solve */
    double time_to_1e6;     /* seconds until energy <= 1e-6 (-1: never) */
    double time_to_1e12;    /* seconds until energy <= 1e-12 (-1: never) */
    double time_to[ELSA_DECADES]; /* time_to[k]: seconds until energy <= 10^-k,
                                     k = 0 .. ELSA_DECADES - 1 (-1: never) */
    double mu;              /* final damping (Gauss-Newton) */
} elsa_embed_dihedral_report;

typedef struct elsa_embed_dihedral_solver elsa_embed_dihedral_solver;

/* Analyses topology t (kept by reference: t must outlive the solver): the
 * variable map, the pattern of J^T J, and CHOLMOD's symbolic factorization.
 * *out is freed by the caller with elsa_embed_dihedral_solver_free.
 * opts may be NULL (defaults).  Errors: ELSA_EINPUT when t has no interior
 * edge, ELSA_ENOMEM, ELSA_ENUMERIC (CHOLMOD). */
ELSA_API int elsa_embed_dihedral_solver_alloc(elsa_context *ctx, const elsa_topology *t,
                                              const elsa_embed_dihedral_options *opts,
                                              elsa_embed_dihedral_solver **out);

/* Frees *s, sets *s = NULL; NULL-safe. */
ELSA_API void elsa_embed_dihedral_solver_free(elsa_embed_dihedral_solver **s);

/* Replaces the solver's options (e.g. to switch method between runs). */
ELSA_API void elsa_embed_dihedral_solver_set_options(elsa_embed_dihedral_solver *s,
                                                     const elsa_embed_dihedral_options *opts);

/* Solves for the bending angles given corner angles theta of target lengths
 * L (E; needed for the loops' translations, may be NULL only on a topology
 * without loops): beta holds the initial guess on entry
 * (NaN entries on interior edges are read as 0) and the result on return
 * (boundary edges NaN).  report may be NULL.  Returns ELSA_OK whenever a
 * result was produced -- check report->converged -- and ELSA_ENUMERIC only
 * when the solve broke down (then beta holds the best iterate).  Other
 * errors: ELSA_EUSAGE when L is NULL on a topology with loops, or L-BFGS is
 * asked of a build without liblbfgs; ELSA_ENOMEM (CHOLMOD, L-BFGS). */
ELSA_API int elsa_embed_dihedral_solve(elsa_context *ctx, elsa_embed_dihedral_solver *s,
                                       const double *L, const double *theta, double *beta,
                                       elsa_embed_dihedral_report *report);

/* Number of unknowns (interior edges), of residuals (3 per interior vertex,
 * 6 per loop) and of holonomy loops. */
ELSA_API int32_t elsa_embed_dihedral_solver_unknowns(const elsa_embed_dihedral_solver *s);
ELSA_API int32_t elsa_embed_dihedral_solver_residuals(const elsa_embed_dihedral_solver *s);
ELSA_API int32_t elsa_embed_dihedral_solver_loops(const elsa_embed_dihedral_solver *s);

/* Nonzeros of the Cholesky factor of J^T J and the flops of one numeric
 * factorization, from the analysis. */
ELSA_API int64_t elsa_embed_dihedral_solver_factor_nnz(const elsa_embed_dihedral_solver *s);
ELSA_API double elsa_embed_dihedral_solver_factor_flops(const elsa_embed_dihedral_solver *s);

/* Short name of a stop reason ("energy", "step", ...). */
ELSA_API const char *elsa_embed_stop_reason_name(int stop);

#ifdef __cplusplus
}
#endif
#endif
