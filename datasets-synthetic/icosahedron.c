/* elsa synth: the icosahedron pair (paper Fig. 1) and geodesic spheres. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth_internal.h"

void synth_icosahedron_base(double X[36], int32_t T[60])
{
    const double h = 1.0 / sqrt(5.0), r = 2.0 / sqrt(5.0);
    X[0] = 0, X[1] = 0, X[2] = 1;
    for (int k = 0; k < 5; k++) {
        double a = 2.0 * M_PI * k / 5.0, b = a + M_PI / 5.0;
        X[3 * (1 + k)] = r * cos(a), X[3 * (1 + k) + 1] = r * sin(a), X[3 * (1 + k) + 2] = h;
        X[3 * (6 + k)] = r * cos(b), X[3 * (6 + k) + 1] = r * sin(b), X[3 * (6 + k) + 2] = -h;
    }
    X[33] = 0, X[34] = 0, X[35] = -1;
    int f = 0;
    for (int k = 0; k < 5; k++) {
        int u0 = 1 + k, u1 = 1 + (k + 1) % 5, l0 = 6 + k, l1 = 6 + (k + 1) % 5;
        int32_t tri[4][3] = {{0, u0, u1}, {u0, l0, u1}, {l0, l1, u1}, {11, l1, l0}};
        for (int t = 0; t < 4; t++, f++)
            memcpy(T + 3 * f, tri[t], sizeof tri[t]);
    }
}

int synth_geodesic_sphere(elsa_context *ctx, int32_t k, double **Xout, int32_t **Tout)
{
    if (k < 1 || k > 2000)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: geodesic frequency %d out of range", k);
    double B[36];
    int32_t BT[60];
    synth_icosahedron_base(B, BT);
    int32_t V = 10 * k * k + 2, F = 20 * k * k;
    double *X = elsa_malloc(ctx, (size_t)V * 3, sizeof *X);
    int32_t *T = elsa_malloc(ctx, (size_t)F * 3, sizeof *T);
    int32_t *idx = elsa_malloc(ctx, (size_t)(k + 1) * (size_t)(k + 1), sizeof *idx);
    if (!X || !T || !idx) {
        elsa_free(X), elsa_free(T), elsa_free(idx);
        return ELSA_ENOMEM;
    }
    memcpy(X, B, sizeof B);
    int32_t nv = 12;
    /* the 30 edges, in order of first appearance, with k - 1 points each */
    int32_t ea[30], eb[30], ebase[30], ne = 0;
    for (int f = 0; f < 20; f++)
        for (int s = 0; s < 3; s++) {
            int32_t p = BT[3 * f + s], q = BT[3 * f + (s + 1) % 3];
            if (p > q)
                continue;
            ea[ne] = p, eb[ne] = q, ebase[ne] = nv;
            for (int32_t t = 1; t < k; t++, nv++)
                for (int d = 0; d < 3; d++)
                    X[3 * nv + d] = B[3 * p + d] + (B[3 * q + d] - B[3 * p + d]) * t / k;
            ne++;
        }
    int32_t nf = 0;
    for (int f = 0; f < 20; f++) {
        const int32_t A = BT[3 * f], Bv = BT[3 * f + 1], C = BT[3 * f + 2];
        /* vertex id of lattice point (i, j) = A + i/k (B - A) + j/k (C - A) */
        for (int32_t i = 0; i <= k; i++)
            for (int32_t j = 0; i + j <= k; j++) {
                int32_t id = -1, p = -1, q = -1, t = 0;
                if (i == 0 && j == 0)
                    id = A;
                else if (i == k)
                    id = Bv;
                else if (j == k)
                    id = C;
                else if (j == 0)
                    p = A, q = Bv, t = i;
                else if (i == 0)
                    p = A, q = C, t = j;
                else if (i + j == k)
                    p = Bv, q = C, t = j;
                else {
                    id = nv++;
                    for (int d = 0; d < 3; d++)
                        X[3 * id + d] = B[3 * A + d] + (B[3 * Bv + d] - B[3 * A + d]) * i / k +
                                        (B[3 * C + d] - B[3 * A + d]) * j / k;
                }
                if (p >= 0) {
                    int32_t lo = p < q ? p : q, hi = p < q ? q : p, e = 0;
                    while (e < ne && !(ea[e] == lo && eb[e] == hi))
                        e++;
                    id = ebase[e] + (p < q ? t - 1 : k - t - 1);
                }
                idx[i * (k + 1) + j] = id;
            }
        for (int32_t i = 0; i < k; i++)
            for (int32_t j = 0; i + j < k; j++) {
                T[3 * nf] = idx[i * (k + 1) + j];
                T[3 * nf + 1] = idx[(i + 1) * (k + 1) + j];
                T[3 * nf + 2] = idx[i * (k + 1) + j + 1];
                nf++;
                if (i + j + 2 <= k) {
                    T[3 * nf] = idx[(i + 1) * (k + 1) + j];
                    T[3 * nf + 1] = idx[(i + 1) * (k + 1) + j + 1];
                    T[3 * nf + 2] = idx[i * (k + 1) + j + 1];
                    nf++;
                }
            }
    }
    for (int32_t v = 0; v < V; v++) {
        double *x = X + 3 * v, n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        x[0] /= n, x[1] /= n, x[2] /= n;
    }
    elsa_free(idx);
    *Xout = X;
    *Tout = T;
    return ELSA_OK;
}

static double volume(int32_t F, const int32_t *T, const double *X)
{
    double v = 0;
    for (int32_t f = 0; f < F; f++) {
        const double *a = X + 3 * T[3 * f], *b = X + 3 * T[3 * f + 1], *c = X + 3 * T[3 * f + 2];
        v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return v / 6.0;
}

int elsa_synth_icosahedron(elsa_context *ctx, elsa_synth_set **out)
{
    static const char *const keys[] = {"shape", "volume"};
    elsa_synth_set *s = NULL;
    int rc = synth_set_alloc(ctx, "icosahedron", 2, 12, 20, 2, keys, 1, &s);
    if (rc)
        return rc;
    double *A = s->priv->X_all, *B = A + 36;
    synth_icosahedron_base(A, s->faces);
    memcpy(B, A, 36 * sizeof *A);
    /* Vertex 0 = (0, 0, 1); its neighbours 1..5 all lie on z = h exactly
     * (the same constant), so the reflection changes z only: z' = 2h - 1,
     * and |z' - h| = |1 - h| to rounding, so all 30 lengths agree. */
    const double h = A[5];
    B[2] = h - (A[2] - h);
    if ((rc = synth_set_name(ctx, s, 0, "regular")) || (rc = synth_set_name(ctx, s, 1, "pushed")) ||
        (rc = synth_set_value(ctx, s, 0, 0, "regular")) ||
        (rc = synth_set_value(ctx, s, 1, 0, "pushed")) ||
        (rc = synth_set_value(ctx, s, 0, 1, "%.17g", volume(20, s->faces, A))) ||
        (rc = synth_set_value(ctx, s, 1, 1, "%.17g", volume(20, s->faces, B)))) {
        elsa_synth_set_free(&s);
        return rc;
    }
    s->genus = 0;
    s->boundary_loops = 0;
    snprintf(s->note, sizeof s->note,
             "2 icosahedra, V 12 F 20: regular and vertex 0 pushed in (same edge lengths)");
    *out = s;
    return ELSA_OK;
}
