/* elsa synth: bend (ellipsoids from geodesic spheres, bent) and the shared
 * options of the shape kinds. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth_internal.h"

elsa_synth_shape_options elsa_synth_shape_options_default(void)
{
    elsa_synth_shape_options o = {.seed = 1, .vertices = 2500, .angle = 90.0, .steps = 2,
                                  .open = 0, .stretch = 4.0};
    return o;
}

int synth_check_shape_options(elsa_context *ctx, const elsa_synth_shape_options *o)
{
    if (o->vertices < 12 || o->vertices > 400000)
        return elsa_error(ctx, ELSA_EUSAGE, "vertices %d out of range [12, 400000]",
                          o->vertices);
    if (!(o->angle >= 0 && o->angle <= 180))
        return elsa_error(ctx, ELSA_EUSAGE, "angle %g out of range [0, 180] degrees", o->angle);
    if (o->steps < 2 || o->steps > 1000)
        return elsa_error(ctx, ELSA_EUSAGE, "steps %d out of range [2, 1000]", o->steps);
    if (!(o->stretch > 0 && o->stretch < 1e6))
        return elsa_error(ctx, ELSA_EUSAGE, "stretch %g must be positive", o->stretch);
    return ELSA_OK;
}

int elsa_synth_bend(elsa_context *ctx, const elsa_synth_shape_options *opts,
                    elsa_synth_set **out)
{
    elsa_synth_shape_options o = opts ? *opts : elsa_synth_shape_options_default();
    int rc = synth_check_shape_options(ctx, &o);
    if (rc)
        return rc;
    const double ax[3] = {2.5, 1.0, 0.8}, cut = 0.8 * ax[0];
    int32_t k = (int32_t)lround(sqrt((o.vertices - 2) / 10.0));
    if (k < 1)
        k = 1;
    double *S = NULL;
    int32_t *T = NULL;
    if ((rc = synth_geodesic_sphere(ctx, k, &S, &T)))
        return rc;
    int32_t V0 = 10 * k * k + 2, F0 = 20 * k * k, V = V0, F = F0;
    for (int32_t v = 0; v < V0; v++)
        for (int d = 0; d < 3; d++)
            S[3 * v + d] *= ax[d];
    int32_t *map = elsa_malloc(ctx, (size_t)V0, sizeof *map);
    if (!map) {
        rc = ELSA_ENOMEM;
        goto done;
    }
    if (o.open) { /* keep faces with every vertex at x <= cut, renumber */
        for (int32_t v = 0; v < V0; v++)
            map[v] = -1;
        F = 0;
        for (int32_t f = 0; f < F0; f++) {
            const int32_t *t = T + 3 * f;
            if (S[3 * t[0]] > cut || S[3 * t[1]] > cut || S[3 * t[2]] > cut)
                continue;
            memmove(T + 3 * F, t, 3 * sizeof *t);
            for (int c = 0; c < 3; c++)
                map[T[3 * F + c]] = 0;
            F++;
        }
        V = 0;
        for (int32_t v = 0; v < V0; v++)
            if (map[v] == 0) {
                memmove(S + 3 * V, S + 3 * v, 3 * sizeof *S);
                map[v] = V++;
            }
        for (int32_t i = 0; i < 3 * F; i++)
            T[i] = map[T[i]];
    }
    static const char *const keys[] = {"angle", "open"};
    elsa_synth_set *s = NULL;
    if ((rc = synth_set_alloc(ctx, "bend", o.steps, V, F, 2, keys, 1, &s)))
        goto done;
    memcpy(s->faces, T, sizeof(int32_t) * 3 * (size_t)F);
    for (int32_t i = 0; i < o.steps && !rc; i++) {
        double deg = o.angle * i / (o.steps - 1), a = deg * M_PI / 180.0;
        double *X = s->priv->X_all + (size_t)i * (size_t)V * 3;
        for (int32_t v = 0; v < V; v++)
            synth_arc_bend(-ax[0], 2.0 * ax[0], a, S + 3 * v, X + 3 * v);
        if (!(rc = synth_set_name(ctx, s, i, "bend%03d", i)) &&
            !(rc = synth_set_value(ctx, s, i, 0, "%.17g", deg)))
            rc = synth_set_value(ctx, s, i, 1, "%d", o.open ? 1 : 0);
    }
    if (rc) {
        elsa_synth_set_free(&s);
        goto done;
    }
    s->genus = 0;
    s->boundary_loops = o.open ? 1 : 0;
    snprintf(s->note, sizeof s->note,
             "%d %s ellipsoids (2.5 x 1 x 0.8, geodesic frequency %d) bent 0..%g degrees: "
             "V %d F %d",
             o.steps, o.open ? "open" : "closed", k, o.angle, V, F);
    *out = s;
done:
    elsa_free(map);
    elsa_free(S);
    elsa_free(T);
    return rc;
}

void elsa_synth_bend_deform(int32_t V, double *X)
{
    for (int32_t i = 0; i < V; i++) {
        double *x = X + 3 * i, x0 = x[0], y0 = x[1], z0 = x[2];
        x[0] += 0.08 * sin(1.3 * y0 + 0.7 * z0);
        x[1] += 0.08 * sin(0.9 * x0 + 1.1 * z0);
        x[2] += 0.08 * sin(1.2 * x0 + 0.5 * y0);
    }
}
