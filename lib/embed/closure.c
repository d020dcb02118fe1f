/* elsa embed: vertex-figure closure, its residual and exact Jacobian. */
#include "embed/closure.h"

#include <math.h>
#include <string.h>

static int corner_of(const int32_t *face, int32_t v)
{
    return face[0] == v ? 0 : face[1] == v ? 1 : 2;
}

/* Corner angle at v of ring face i. */
static double ring_theta(const elsa_topology *t, const double *theta, int32_t v, int32_t idx)
{
    int32_t f = t->ring_face[idx];
    return theta[3 * f + corner_of(t->faces + 3 * f, v)];
}

/* S <- Rz(a) S and S <- Rx(a) S on row-major 3 x 3 S. */
static void lmul_rz(double *S, double a)
{
    double c = cos(a), s = sin(a);
    for (int j = 0; j < 3; j++) {
        double r0 = S[j], r1 = S[3 + j];
        S[j] = c * r0 - s * r1;
        S[3 + j] = s * r0 + c * r1;
    }
}

static void lmul_rx(double *S, double a)
{
    double c = cos(a), s = sin(a);
    for (int j = 0; j < 3; j++) {
        double r1 = S[3 + j], r2 = S[6 + j];
        S[3 + j] = c * r1 - s * r2;
        S[6 + j] = s * r1 + c * r2;
    }
}

/* Builds P from the right; when U is non-NULL stores u_i = S_i^T e_x (the
 * body-frame rotation axis of beta_i) as U[3i..3i+2]. */
static void product_with_axes(const elsa_topology *t, const double *theta, const double *beta,
                              int32_t v, double *P, double *U)
{
    const int32_t s = t->ring_start[v], k = t->ring_start[v + 1] - s;
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(P, I, sizeof I);
    if (t->vertex_boundary[v])
        return;
    if (U)
        memcpy(U, P, 3 * sizeof(double)); /* u_0 = e_x */
    lmul_rx(P, beta[t->ring_edge[s]]);
    for (int32_t i = k - 1; i >= 1; i--) {
        lmul_rz(P, ring_theta(t, theta, v, s + i));
        if (U)
            memcpy(U + 3 * i, P, 3 * sizeof(double));
        lmul_rx(P, beta[t->ring_edge[s + i]]);
    }
    lmul_rz(P, ring_theta(t, theta, v, s));
}

void elsa_embed_closure_product(const elsa_topology *t, const double *theta, const double *beta,
                                int32_t v, double P[9])
{
    product_with_axes(t, theta, beta, v, P, NULL);
}

void elsa_embed_rotation_quaternion(const double P[9], double q[4])
{
    double tr = P[0] + P[4] + P[8];
    if (tr > 0) {
        double s = 2 * sqrt(1 + tr);
        q[0] = 0.25 * s;
        q[1] = (P[7] - P[5]) / s;
        q[2] = (P[2] - P[6]) / s;
        q[3] = (P[3] - P[1]) / s;
    } else if (P[0] > P[4] && P[0] > P[8]) {
        double s = 2 * sqrt(1 + P[0] - P[4] - P[8]);
        q[0] = (P[7] - P[5]) / s;
        q[1] = 0.25 * s;
        q[2] = (P[1] + P[3]) / s;
        q[3] = (P[2] + P[6]) / s;
    } else if (P[4] > P[8]) {
        double s = 2 * sqrt(1 + P[4] - P[0] - P[8]);
        q[0] = (P[2] - P[6]) / s;
        q[1] = (P[1] + P[3]) / s;
        q[2] = 0.25 * s;
        q[3] = (P[5] + P[7]) / s;
    } else {
        double s = 2 * sqrt(1 + P[8] - P[0] - P[4]);
        q[0] = (P[3] - P[1]) / s;
        q[1] = (P[2] + P[6]) / s;
        q[2] = (P[5] + P[7]) / s;
        q[3] = 0.25 * s;
    }
    if (q[0] < 0)
        for (int i = 0; i < 4; i++)
            q[i] = -q[i];
}

double elsa_embed_closure_energy(const elsa_topology *t, const double *theta, const double *beta,
                                 double *per_vertex)
{
    double E = 0;
    for (int32_t v = 0; v < t->V; v++) {
        double ev = 0;
        if (!t->vertex_boundary[v]) {
            double P[9];
            product_with_axes(t, theta, beta, v, P, NULL);
            /* ||P - I||_F^2 = 2 (3 - trace P) for a rotation; accurate form
             * 8 |q_vec|^2 avoids cancellation near the identity. */
            double q[4];
            elsa_embed_rotation_quaternion(P, q);
            ev = 8 * (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        }
        if (per_vertex)
            per_vertex[v] = ev;
        E += ev;
    }
    return E;
}

double elsa_embed_closure_residual(const elsa_topology *t, const double *theta, const double *beta,
                                   int32_t v, double r[3], double *J)
{
    const int32_t k = t->ring_start[v + 1] - t->ring_start[v];
    double P[9], q[4];
    /* J first receives the body axes u_i, then is turned into dr/dbeta in
     * place: row i depends on axis i only. */
    product_with_axes(t, theta, beta, v, P, J);
    if (t->vertex_boundary[v]) {
        r[0] = r[1] = r[2] = 0;
        if (J)
            memset(J, 0, sizeof(double) * 3 * (size_t)k);
        return 0;
    }
    elsa_embed_rotation_quaternion(P, q);
    const double c = sqrt(8.0);
    for (int d = 0; d < 3; d++)
        r[d] = c * q[d + 1];
    for (int32_t i = 0; J && i < k; i++) {
        /* dq_vec/dbeta_i = (q_w u + q_vec x u) / 2 for the body axis u = u_i */
        double *u = J + 3 * i;
        double x = q[2] * u[2] - q[3] * u[1];
        double y = q[3] * u[0] - q[1] * u[2];
        double z = q[1] * u[1] - q[2] * u[0];
        u[0] = 0.5 * c * (q[0] * u[0] + x);
        u[1] = 0.5 * c * (q[0] * u[1] + y);
        u[2] = 0.5 * c * (q[0] * u[2] + z);
    }
    return r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
}
