/* elsa embed: closure of vertex figures (the paper's "ladybug walk").
 *
 * For an interior vertex v with one-ring w_0..w_{k-1} (counter-clockwise,
 * mesh/topology.h), theta_i the corner angle at v of face (v, w_i, w_{i+1})
 * and beta_i the bending angle of edge (v, w_i) (mesh/geometry.h):
 *
 *   P_v = Rz(theta_0) Rx(beta_1) Rz(theta_1) Rx(beta_2) ... Rz(theta_{k-1}) Rx(beta_0)
 *
 * Rz, Rx right-handed rotations.  P_v = I for the angles of any real mesh.
 * The closure energy is the paper's E = sum_v ||P_v - I||_F^2 (Eq. 2-3),
 * = sum_v 8 sin^2(phi_v / 2) with phi_v the rotation angle of P_v.
 *
 * The residual used by Gauss-Newton is r_v = sqrt(8) q_vec(P_v), the vector
 * part of P_v's unit quaternion (scalar part >= 0): sum_v |r_v|^2 = E exactly,
 * and r_v vanishes only at P_v = I.
 *
 * Sizes: theta F x 3 (corner angles, elsa_mesh_corner_angles), beta E.
 */
#ifndef ELSA_EMBED_CLOSURE_H
#define ELSA_EMBED_CLOSURE_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Unit quaternion q = (w, x, y, z) of the rotation matrix P (3 x 3,
 * row-major) with w >= 0, by Shepperd's method (stable near any angle). */
ELSA_API void elsa_embed_rotation_quaternion(const double P[9], double q[4]);

/* P (3 x 3, row-major) of interior vertex v.  Boundary vertices: identity. */
ELSA_API void elsa_embed_closure_product(const elsa_topology *t, const double *theta,
                                         const double *beta, int32_t v, double P[9]);

/* Closure energy sum_v ||P_v - I||_F^2 over interior vertices.  When
 * per_vertex is non-NULL it receives each vertex's term (0 on the boundary). */
ELSA_API double elsa_embed_closure_energy(const elsa_topology *t, const double *theta,
                                          const double *beta, double *per_vertex);

/* Residual r (3) of interior vertex v and, when J is non-NULL, the exact
 * Jacobian stored transposed: J is k x 3 (k = degree of v), row i holding
 * dr/dbeta of ring edge i (edge t->ring_edge[ring_start[v] + i]).  Boundary
 * vertices give r = 0 and J = 0.  Returns |r|^2 (the vertex's energy). */
ELSA_API double elsa_embed_closure_residual(const elsa_topology *t, const double *theta,
                                            const double *beta, int32_t v, double r[3], double *J);

#ifdef __cplusplus
}
#endif
#endif
