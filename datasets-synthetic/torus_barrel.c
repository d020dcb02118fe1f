/* elsa synth: the torus and the tall barrel (paper section 6 failure case). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth_internal.h"

int elsa_synth_torus_barrel(elsa_context *ctx, const elsa_synth_shape_options *opts,
                            elsa_synth_set **out)
{
    elsa_synth_shape_options o = opts ? *opts : elsa_synth_shape_options_default();
    int rc = synth_check_shape_options(ctx, &o);
    if (rc)
        return rc;
    const double R = 1.0, r = 0.4;
    int32_t nv = (int32_t)lround(sqrt(o.vertices / (R / r)));
    if (nv < 3)
        nv = 3;
    int32_t nu = (int32_t)lround(nv * R / r);
    if (nu < 3)
        nu = 3;
    int32_t V = nu * nv, F = 2 * V;
    static const char *const keys[] = {"shape", "stretch"};
    elsa_synth_set *s = NULL;
    if ((rc = synth_set_alloc(ctx, "torus-barrel", 2, V, F, 2, keys, 1, &s)))
        return rc;
    elsa_rng rng;
    elsa_rng_seed(&rng, o.seed);
    int32_t f = 0;
    for (int32_t i = 0; i < nu; i++)
        for (int32_t j = 0; j < nv; j++) {
            /* quad (i,j) (i+1,j) (i+1,j+1) (i,j+1) is counter-clockwise outside */
            int32_t a = i * nv + j, b = ((i + 1) % nu) * nv + j;
            int32_t c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
            int32_t *t = s->faces + 3 * f;
            if (elsa_rng_next(&rng) >> 63) {
                t[0] = a, t[1] = b, t[2] = c, t[3] = a, t[4] = c, t[5] = d;
            } else {
                t[0] = a, t[1] = b, t[2] = d, t[3] = b, t[4] = c, t[5] = d;
            }
            f += 2;
        }
    double *A = s->priv->X_all, *B = A + 3 * (size_t)V;
    for (int32_t i = 0; i < nu; i++)
        for (int32_t j = 0; j < nv; j++) {
            double u = 2.0 * M_PI * i / nu, v = 2.0 * M_PI * j / nv, *x = A + 3 * (i * nv + j);
            x[0] = (R + r * cos(v)) * cos(u), x[1] = (R + r * cos(v)) * sin(u), x[2] = r * sin(v);
        }
    for (int32_t k = 0; k < V; k++)
        B[3 * k] = A[3 * k], B[3 * k + 1] = A[3 * k + 1], B[3 * k + 2] = o.stretch * A[3 * k + 2];
    if ((rc = synth_set_name(ctx, s, 0, "torus")) || (rc = synth_set_name(ctx, s, 1, "barrel")) ||
        (rc = synth_set_value(ctx, s, 0, 0, "torus")) ||
        (rc = synth_set_value(ctx, s, 1, 0, "barrel")) ||
        (rc = synth_set_value(ctx, s, 0, 1, "1")) ||
        (rc = synth_set_value(ctx, s, 1, 1, "%.17g", o.stretch))) {
        elsa_synth_set_free(&s);
        return rc;
    }
    s->genus = 1;
    s->boundary_loops = 0;
    snprintf(s->note, sizeof s->note,
             "torus (R 1, r 0.4, %d x %d quads, random diagonals) and barrel (z x %g): V %d F %d",
             nu, nv, o.stretch, V, F);
    *out = s;
    return ELSA_OK;
}
