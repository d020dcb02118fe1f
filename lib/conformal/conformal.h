/* elsa conformal: discrete conformal factors (Springborn, Schroeder and
 * Pinkall 2008, "Conformal equivalence of triangle meshes"), the conformal
 * map of a genus-0 mesh to the unit sphere, the conformal morph through the
 * embedder, and hole closing.
 *
 * Conventions.
 *  - A conformal factor is one number u_i per vertex; the lengths
 *    a_ij (E, edge order of the topology) become
 *        b_ij = exp((u_i + u_j) / 2) a_ij,
 *    i.e. lambda_ij = 2 log l_ij shifts by u_i + u_j.
 *  - Corner angles come from lengths by elsa_corner_angle, whose degenerate
 *    convention (pi, 0, 0 when a triangle inequality fails) is the paper's
 *    continuous extension of the energy beyond the realisable triangles.
 *  - The angle defect at a free vertex i is Theta_i - sum of its corner
 *    angles (target minus current): the gradient of the convex energy
 *        E(u) = sum_faces [ sum_sides alpha_opp lambda~ + 2 sum_corners Lob(alpha)
 *                           - pi/2 sum_sides lambda~ ] + sum_free Theta_i u_i
 *    (lambda~ = 2 log a + u_i + u_j, Lob the Lobachevsky function), whose
 *    Hessian is the cotan Laplacian of the current lengths (weights
 *    (cot alpha + cot beta) / 2; degenerate faces contribute zero).
 *  - Sizes: L is E, u and Theta are V, X is V x 3 row-major, a planar layout
 *    is V x 2 row-major.
 */
#ifndef ELSA_CONFORMAL_CONFORMAL_H
#define ELSA_CONFORMAL_CONFORMAL_H

#include "embed/embedder.h"
#include "mesh/mesh.h"
#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the variational problem --------------------------------------------- */

/* The Lobachevsky function Lob(x) = -int_0^x log|2 sin t| dt = Cl2(2x) / 2:
 * odd, pi-periodic, zero at 0, pi/2, pi; accurate to a few ulps (series in
 * Bernoulli numbers / zeta values after reduction to |2x| <= pi). */
ELSA_API double elsa_lobachevsky(double x);

typedef struct elsa_conformal_options {
    double defect_tol;   /* stop when max |angle defect| <= this (1e-10 rad) */
    int max_iterations;  /* Newton iterations at most (100) */
    int final_step;      /* after the tolerance is met, one more Newton step,
                            kept when it lowers the largest defect (default 1:
                            quadratic convergence takes the defect from ~1e-10
                            to rounding level almost for free, which the layout
                            and the cross-ratios need) */
    int32_t pole;        /* sphere: the vertex sent to the pole; -1 (default):
                            the vertex of highest degree, lowest id among ties */
    int centre;          /* sphere: Moebius-centre the result (default 1) */
    double centre_tol;   /* sphere: stop centring at |centroid| <= this (1e-13) */
    int align;           /* sphere: rotate onto the input's positions when given
                            (default 1); never a reflection, never a move of the
                            centre */
} elsa_conformal_options;

/* The documented defaults. */
ELSA_API elsa_conformal_options elsa_conformal_options_default(void);

typedef struct elsa_conformal_report {
    int iterations;         /* Newton steps taken */
    int halvings;           /* line-search step halvings in all */
    int factorizations;     /* numeric Cholesky factorizations */
    double defect_initial;  /* max |Theta_i - angle sum| over free vertices at the start */
    double defect;          /* ... at the result */
    double energy_initial, energy; /* the convex energy (up to a constant) */
    int converged;          /* defect <= defect_tol */
    int32_t free_vertices;  /* unknowns */
    int32_t degenerate_faces;  /* faces violating a triangle inequality at the result */
    int32_t first_degenerate;  /* the first of them, -1 when none */
    double seconds;
} elsa_conformal_report;

/* The conformal factors u (V, in/out) such that the lengths
 * exp((u_i + u_j)/2) L_ij have angle sum Theta_i at every vertex with
 * fixed[i] == 0; vertices with fixed[i] != 0 keep their entry value of u.
 * fixed may be NULL (nothing fixed): then sum Theta must equal pi F (the
 * energy is invariant under u + c only then) and u is pinned at the lowest
 * vertex id; a connected mesh is required.  On entry u is the initial guess.
 * Newton's method with CHOLMOD (pattern of the free vertices' adjacency,
 * analysed once) and an Armijo backtracking line search on the energy.
 * Returns ELSA_OK when converged; ELSA_ENUMERIC when the iteration stops
 * without reaching defect_tol, or a factorization or solve fails (u holds
 * the last iterate, report filled); ELSA_EINPUT for lengths that are not
 * positive and finite, a non-finite u or free Theta entry, a disconnected
 * mesh without fixed vertices, or inconsistent Theta; ELSA_EUSAGE for a
 * NULL t, L, Theta or u, or bad options; ELSA_ENOMEM.  A result with
 * degenerate faces is still
 * ELSA_OK (report->degenerate_faces says so): the paper's extended energy
 * has its minimiser there, but no flip-free triangulation realises it. */
ELSA_API int elsa_conformal_factors(elsa_context *ctx, const elsa_topology *t, const double *L,
                                    const double *Theta, const uint8_t *fixed, double *u,
                                    const elsa_conformal_options *opts,
                                    elsa_conformal_report *report);

/* The energy E(u) of the header comment (fixed may be NULL). */
ELSA_API double elsa_conformal_energy(const elsa_topology *t, const double *L,
                                      const double *Theta, const uint8_t *fixed,
                                      const double *u);

/* Angle sums (V) of the lengths L: the sum of the corner angles at each
 * vertex (elsa_corner_angle's degenerate convention). */
ELSA_API void elsa_conformal_angle_sums(const elsa_topology *t, const double *L, double *sums);

/* Lengths out[e] = exp(k (u_a + u_b) / 2) L[e] for edge e = (a, b): the
 * conformal morph at parameter k (k = 1: the full change). */
ELSA_API void elsa_conformal_lengths(const elsa_topology *t, const double *L, const double *u,
                                     double k, double *out);

/* ---- the map to the sphere ----------------------------------------------- */

typedef struct elsa_conformal_sphere {
    int32_t V;
    double *u;       /* V: b_ij = exp((u_i + u_j)/2) a_ij, b the chords of X */
    double *X;       /* V x 3 on the unit sphere, faces as the input's */
    double *plane;   /* V x 2: the flattened layout (the pole's row is NaN) */
    int32_t pole;    /* the vertex removed and sent to the pole */
    int32_t poles_tried; /* automatic pole: poles tried until one gave a
                            flip-free flattening (1 when the first did) */
    elsa_conformal_report flatten;  /* the flattening solve */
    double conformal_residual; /* max over vertices of the spread (max - min) of
                                  the per-corner estimates
                                  log(b_ij/a_ij) + log(b_ik/a_ik) - log(b_jk/a_jk)
                                  of u_i; 0 for an exact conformal map */
    double radius_error;       /* max over vertices of ||X_i| - 1| */
    double centroid_norm;      /* |mean of X_i| after centring */
    int centring_iterations;
    double spherical_area;     /* sum of the signed areas of the geodesic
                                  triangles: 4 pi for a flip-free sphere */
    int32_t inverted_faces;    /* faces with negative spherical area */
    double seconds_flatten, seconds_centre, seconds_total;
} elsa_conformal_sphere;

/* Maps the closed genus-0 mesh with topology t and lengths L to the unit
 * sphere by the recipe of Springborn et al.: the pole vertex's star is
 * rescaled so that all its edges are equal, the pole removed, the rest
 * flattened (angle sums 2 pi inside, u = 0 on the former neighbours), laid
 * out in the plane face by face (breadth first from the face deepest inside),
 * lifted by inverse stereographic projection (pole at (0, 0, -1); orientation
 * kept: outward normals stay outward), and Moebius-centred: the conformal
 * (Douady-Earle) barycentre of the vertices is moved to the origin by
 * hyperbolic translations, so the vertex centroid is 0 and the result is
 * unique up to a rotation (then fixed by aligning to Xref when given).
 * With opts->pole = -1 the pole is the vertex of highest degree; when its
 * flattening has a degenerate face (the pole lies inside that face's
 * circumcircle on the sphere, so the projection from it flips the face), a
 * vertex of that face is tried next, up to 8 poles.
 * Xref (V x 3, may be NULL): the input positions, only for that rotation.
 * opts may be NULL.  *out is set on success (free with
 * elsa_conformal_sphere_free).  Errors: ELSA_EINPUT when t is not one closed
 * genus-0 manifold (boundary, handles or several components: the message
 * says which and suggests elsa close-holes for boundaries) or for bad lengths;
 * ELSA_EUSAGE for a pole out of range or bad options; ELSA_ENUMERIC when the
 * flattening does not converge, or when its solution has degenerate triangles
 * ("no flip-free conformal map": the message names the first face), or the
 * centring fails; ELSA_ENOMEM. */
ELSA_API int elsa_conformal_sphere_alloc(elsa_context *ctx, const elsa_topology *t,
                                         const double *L, const double *Xref,
                                         const elsa_conformal_options *opts,
                                         elsa_conformal_sphere **out);

/* Frees *s, sets *s = NULL; NULL-safe. */
ELSA_API void elsa_conformal_sphere_free(elsa_conformal_sphere **s);

/* ---- the morph through the embedder --------------------------------------- */

enum elsa_conformal_violation {
    ELSA_CONFORMAL_REFUSE = 0, /* refuse frames violating a triangle inequality (default) */
    ELSA_CONFORMAL_CLAMP = 1   /* shorten the offending sides until every face holds */
};

typedef struct elsa_conformal_frame {
    double k;                 /* the parameter of this frame */
    int32_t bad_faces;        /* faces violating a triangle inequality before clamping */
    int32_t clamped_edges;    /* edges shortened by the clamp */
    double clamp_max_rel;     /* largest relative shortening */
    elsa_embed_result embed;  /* the embedder's report */
} elsa_conformal_frame;

typedef struct elsa_conformal_morph elsa_conformal_morph;

/* A morph from the mesh (t, X0) along the factors u: frame k has lengths
 * exp(k (u_i + u_j)/2) a_ij (a the lengths of X0).  X1 (V x 3, may be NULL)
 * is the end shape (the spherical mesh): when given, each frame's warm start
 * is the blend (1 - k) beta_0 + k beta_1 of the start's and the end's bending
 * angles (on the circle: beta_1 - beta_0 taken in (-pi, pi]), so frame 0 and
 * frame 1 start at their exact answers; without it, the previous frame's
 * angles.  (Those alone let a fine mesh drift: on spot the last frame then
 * matches the sphere's lengths to 1e-12 but is a crumpled isometric sphere,
 * |r - 1| up to 0.25.)
 * One embedder is analysed here (opts may be NULL: defaults) and reused for
 * every frame; t, X0 and u are kept by reference.  *out is freed with
 * elsa_conformal_morph_free.  Errors: ELSA_EUSAGE (t, X0, u or out NULL),
 * ELSA_EINPUT (a non-finite u), ELSA_ENOMEM, and those of
 * elsa_embed_plan_alloc. */
ELSA_API int elsa_conformal_morph_alloc(elsa_context *ctx, const elsa_topology *t,
                                        const double *X0, const double *u, const double *X1,
                                        const elsa_embed_options *opts,
                                        elsa_conformal_morph **out);

/* Frees *m, sets *m = NULL; NULL-safe. */
ELSA_API void elsa_conformal_morph_free(elsa_conformal_morph **m);

/* Embeds the frame at parameter k into X (V x 3).  Frames are meant to be
 * taken in order: each is warm-started from the previous frame's bending
 * angles and aligned to (and flips counted against) the previous frame (the
 * first one against X0; see X1 above).  Every frame's lengths are checked against the
 * triangle inequalities first: with ELSA_CONFORMAL_REFUSE a violation is
 * ELSA_EINPUT naming the face and by how much; with ELSA_CONFORMAL_CLAMP the
 * longest side of each offending face is shortened to (1 - 1e-6) times the
 * sum of the other two (repeated until every face holds) and the frame
 * embedded, the change reported in frame.  ELSA_EUSAGE for m or X NULL,
 * a non-finite k or an unknown violation mode.  Other errors as
 * elsa_embed_plan_embed; on error the morph state is unchanged. */
ELSA_API int elsa_conformal_morph_frame(elsa_context *ctx, elsa_conformal_morph *m, double k,
                                        int violation, double *X, elsa_conformal_frame *frame);

/* ---- closing holes ---------------------------------------------------------- */

/* The largest |bulge|.  The dome is the paraboloid h(s) = bulge rad (1 - s^2)
 * over the hole (s the fraction of the way from the centre to the rim), so
 * its slope at the rim is 2 bulge: at 10 that is 87 degrees, and the fan's
 * faces are already slivers (height/base about bulge n / (2 pi) for n loop
 * vertices); beyond, rounding starts to merge new vertices (at ~1e18 on a
 * face scan) and then to overflow. */
#define ELSA_CLOSE_HOLES_MAX_BULGE 10.0

typedef struct elsa_close_holes_options {
    int32_t rings;   /* concentric rings of new vertices per hole before the
                        central fan (default 0: a plain fan from the centroid) */
    double bulge;    /* dome height of the fill relative to the hole's mean
                        radius, along its outward normal (default 0: flat);
                        |bulge| <= ELSA_CLOSE_HOLES_MAX_BULGE */
} elsa_close_holes_options;

/* The documented defaults. */
ELSA_API elsa_close_holes_options elsa_close_holes_options_default(void);

typedef struct elsa_close_holes_report {
    int32_t loops;           /* boundary loops closed */
    int32_t vertices_added;
    int32_t faces_added;
    int32_t longest_loop;    /* vertices in the longest loop */
} elsa_close_holes_report;

/* Closes every boundary loop of m: a new vertex at the loop's centroid (the
 * mean of its vertices) joined by a fan, after `rings` rings of
 * interpolated vertices; new faces are oriented consistently with their
 * neighbours.  The first m->V vertices and m->F faces of *out are m's.
 * A closed mesh is copied unchanged (report->loops = 0).  report may be NULL.
 * *out is freed by the caller with elsa_mesh_free.
 * Errors: ELSA_EINPUT when m is not a consistently oriented manifold
 * (elsa_topology_alloc's message) or the closed mesh is not one, or when a
 * hole's fill is unusable geometry: a new vertex with a non-finite
 * coordinate, a new face with a zero-length edge or zero area (by its side
 * lengths); the message names the hole (its index and first vertex) and the
 * vertex or face.  ELSA_EUSAGE for m or out NULL, rings outside 0..1000, a
 * non-finite bulge or |bulge| > ELSA_CLOSE_HOLES_MAX_BULGE, or a result too
 * large for int32 counts; ELSA_ENOMEM.  On error *out is untouched. */
ELSA_API int elsa_conformal_close_holes(elsa_context *ctx, const elsa_mesh *m,
                                        const elsa_close_holes_options *opts, elsa_mesh **out,
                                        elsa_close_holes_report *report);

#ifdef __cplusplus
}
#endif
#endif
