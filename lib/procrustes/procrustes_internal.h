/* elsa procrustes internals shared by set.c, distance.c, opa.c and gpa.c.
 * Not installed; the functions are hidden (no ELSA_API). */
#ifndef ELSA_PROCRUSTES_INTERNAL_H
#define ELSA_PROCRUSTES_INTERNAL_H

#include "procrustes/set.h"

/* A set of n centred configurations of k landmarks in m dimensions.
 * The data are kept coordinate-major: shape i occupies the m x k block
 * data[i m k ...], row c of which is coordinate c of all k landmarks, so the
 * whole set is one (n m) x k row-major matrix D and every cross product
 * X_i^T X_j is an m x m block of D D^T (one dsyrk). */
struct elsa_procrustes_set {
    int64_t n;
    int32_t k;
    int m;
    double *data;     /* n m k, centred */
    double *centroid; /* n m: the centroid subtracted from each row */
    double *size;     /* n: centroid sizes */
    uint8_t *filled;  /* n: row i was set */
    double *gram;     /* (n m)^2, row-major, full; NULL until needed */
};

/* The m x m block (i, j) of the Gram matrix: C[a][b] = sum_p X_i[p][a] X_j[p][b]. */
static inline const double *pset_block(const elsa_procrustes_set *s, int64_t i, int64_t j,
                                       double C[9])
{
    const int m = s->m;
    const int64_t ld = s->n * m;
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++)
            C[a * m + b] = s->gram[(i * m + a) * ld + j * m + b];
    return C;
}

/* Checks that every row was set and computes the Gram matrix once. */
int elsa_procrustes_set_gram(elsa_context *ctx, elsa_procrustes_set *s);

/* Small dense helpers for m x m matrices (m = 2 or 3), row-major. */
double elsa_procrustes_det(int m, const double *A);

/* Sum of the singular values of M, the smallest negated when det M < 0 and
 * reflect == 0 (Dryden & Mardia's signed sum; R shapes riemdist). */
int elsa_procrustes_sv_sum(elsa_context *ctx, int m, const double *M, int reflect, double *sum);

/* The orthogonal R minimising ||A - B R|| for M = A^T B, as R shapes'
 * fort.ROTATION (reflect == 0: det R = +1, the last singular pair flipped
 * when needed) or fort.ROTATEANDREFLECT (reflect != 0): with M = U D V^T,
 * R = V diag(1, .., +-1) U^T. */
int elsa_procrustes_rotation_fit(elsa_context *ctx, int m, const double *M, int reflect,
                                 double *R);

/* C = A B and C = A^T B for m x m matrices (C distinct from A and B). */
void elsa_procrustes_mul(int m, const double *A, const double *B, double *C);
void elsa_procrustes_tmul(int m, const double *A, const double *B, double *C);

#endif
