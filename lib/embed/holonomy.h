/* elsa embed: holonomy around the loops that vertex closure does not see.
 *
 * On a disk or a sphere, closed vertex figures make the face frames
 * consistent.  With h handles and b > 0 boundary loops there are
 * 2h + b - 1 independent non-contractible dual loops (2h when b = 0): around
 * each hole but one, and around and through each handle.  Going once round
 * such a loop, the rigid motions between neighbouring face layouts compose to
 * a holonomy H = (R, t) in SE(3); the lengths and bending angles belong to a
 * mesh only when H = I for every loop, rotation and translation alike.
 * Without these conditions the dihedral solve may close every vertex and
 * still leave a face with eye holes torn or twisted.
 *
 * Loops: a tree-cotree construction (Eppstein 2003) with every boundary
 * vertex merged into one root: a breadth-first tree T of interior edges over
 * the interior vertices plus that root, a breadth-first tree C of the faces
 * over interior edges not in T; each interior edge in neither closes one
 * loop through C.  Topology only: built once per topology.  Cost: a loop
 * of m edges couples all m bending angles, an m x m dense block in the
 * solve's J^T J (the ICT face: 3 loops of a few hundred faces); a scan with
 * hundreds of small holes would pay for each.
 *
 * Face layouts are those of embed/reconstruct.h (first vertex at the origin,
 * first side along +x).  Crossing interior edge e = (a, b) from face f to
 * face g, the motion taking g's layout into f's is the rotation by s beta_e
 * about the line through a with direction a -> b in f's layout (s = +1 when
 * f runs a -> b, -1 otherwise), after placing g's copy of the edge on it.
 *
 * Residual of loop k (6 numbers): sqrt(8) qvec(R) (as for vertex closure,
 * embed/closure.h: |.|^2 = ||R - I||_F^2) and t / h (h a length scale, by
 * default the mean target length), so sum_k |r_k|^2 is the holonomy energy.
 */
#ifndef ELSA_EMBED_HOLONOMY_H
#define ELSA_EMBED_HOLONOMY_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_embed_loops {
    int32_t n;        /* number of loops */
    int32_t *start;   /* n + 1 offsets into face and edge */
    int32_t *face;    /* faces f_0 .. f_{m-1} of each loop, in order */
    int32_t *edge;    /* edge crossed from f_i to f_{i+1 mod m} (interior) */
} elsa_embed_loops;

/* Builds the loop basis of t (2 genus + boundary loops - components with
 * boundary, summed over components).  *out is set (n may be 0); free with
 * elsa_embed_loops_free.  Errors: ELSA_ENOMEM; ELSA_ENUMERIC if the count does not
 * match Euler's formula (a topology this module does not understand). */
ELSA_API int elsa_embed_loops_alloc(elsa_context *ctx, const elsa_topology *t,
                                    elsa_embed_loops **out);

/* Frees *lp, sets *lp = NULL; NULL-safe. */
ELSA_API void elsa_embed_loops_free(elsa_embed_loops **lp);

/* Residual r (6) of loop k for lengths L (E, positive) and bending angles
 * beta (E), with translations divided by h > 0.  When J is non-NULL it
 * receives the exact Jacobian stored transposed, m x 6 (m the loop's
 * length): row i holds dr/dbeta of the loop's edge i.  Returns |r|^2. */
ELSA_API double elsa_embed_holonomy_residual(const elsa_topology *t, const elsa_embed_loops *lp,
                                             int32_t k, const double *L, const double *beta,
                                             double h, double r[6], double *J);

/* Holonomy energy: sum over loops of |r_k|^2 with h = mean of L. */
ELSA_API double elsa_embed_holonomy_energy(const elsa_topology *t, const elsa_embed_loops *lp,
                                           const double *L, const double *beta);

/* Mean of the E lengths L (the default scale h). */
ELSA_API double elsa_embed_holonomy_scale(const elsa_topology *t, const double *L);

#ifdef __cplusplus
}
#endif
#endif
