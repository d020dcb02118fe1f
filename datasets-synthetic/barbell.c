/* elsa synth: barbells with round or box-like ends and two bar lengths, all
 * with one connectivity (paper Fig. 7). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth_internal.h"

enum { BAR_P = 8 }; /* the box ends are p-norm balls: rounded cubes */

int elsa_synth_barbell(elsa_context *ctx, const elsa_synth_shape_options *opts,
                       elsa_synth_set **out)
{
    elsa_synth_shape_options o = opts ? *opts : elsa_synth_shape_options_default();
    int rc = synth_check_shape_options(ctx, &o);
    if (rc)
        return rc;
    const double R = 1.0, r = 0.35, bars[2] = {1.5, 3.0};
    const double d = sqrt(R * R - r * r), an = M_PI - asin(r / R);
    /* rings: na per bulb (the last is the neck), nb between the necks */
    double K = 2.0 * an / (2.0 * M_PI) + bars[1] / (2.0 * M_PI * r);
    int32_t nt = (int32_t)lround(sqrt(o.vertices / K));
    if (nt < 4)
        nt = 4;
    int32_t na = (int32_t)lround(an * nt / (2.0 * M_PI));
    int32_t nb = (int32_t)lround(bars[1] * nt / (2.0 * M_PI * r)) - 1;
    if (na < 2)
        na = 2;
    if (nb < 1)
        nb = 1;
    int32_t nr = 2 * na + nb, V = nr * nt + 2, F = 2 * nt * nr;
    static const char *const keys[] = {"ends", "bar", "bar_length"};
    elsa_synth_set *s = NULL;
    if ((rc = synth_set_alloc(ctx, "barbell", 4, V, F, 3, keys, 1, &s)))
        return rc;
    synth_tube_faces(nr, nt, s->faces);
    static const char *const endname[2] = {"round", "box"}, *const barname[2] = {"short", "long"};
    for (int e = 0; e < 2; e++)
        for (int b = 0; b < 2; b++) {
            int32_t m = 2 * e + b;
            double *X = s->priv->X_all + (size_t)m * (size_t)V * 3, Lb = bars[b];
            double cA = -Lb / 2 - d; /* bulb A centre; its neck plane is z = -Lb/2 */
            for (int32_t j = 0; j <= na; j++) {     /* j = 0 is the pole */
                double a = an * j / na;
                int32_t cnt = j == 0 ? 1 : nt;
                for (int32_t kk = 0; kk < cnt; kk++) {
                    double th = 2.0 * M_PI * kk / nt;
                    double dir[3] = {sin(a) * cos(th), sin(a) * sin(th), -cos(a)}, p[3];
                    if (j == na) { /* the neck: exactly the bar's circle */
                        p[0] = r * cos(th), p[1] = r * sin(th), p[2] = -Lb / 2;
                    } else if (e == 0) {
                        p[0] = R * dir[0], p[1] = R * dir[1], p[2] = cA + R * dir[2];
                    } else {
                        double nrm = pow(pow(fabs(dir[0]), BAR_P) + pow(fabs(dir[1]), BAR_P) +
                                             pow(fabs(dir[2]), BAR_P),
                                         1.0 / BAR_P);
                        p[0] = d * dir[0] / nrm, p[1] = d * dir[1] / nrm;
                        p[2] = cA + d * dir[2] / nrm;
                    }
                    /* bulb A: pole 0 / ring j-1; bulb B: the mirror image */
                    int32_t va = j == 0 ? 0 : 1 + (j - 1) * nt + kk;
                    int32_t vb = j == 0 ? V - 1 : 1 + (nr - j) * nt + kk;
                    memcpy(X + 3 * va, p, sizeof p);
                    X[3 * vb] = p[0], X[3 * vb + 1] = p[1], X[3 * vb + 2] = -p[2];
                }
            }
            for (int32_t j = 1; j <= nb; j++) /* the bar between the necks */
                for (int32_t kk = 0; kk < nt; kk++) {
                    double th = 2.0 * M_PI * kk / nt, *x = X + 3 * (1 + (na - 1 + j) * nt + kk);
                    x[0] = r * cos(th), x[1] = r * sin(th), x[2] = -Lb / 2 + Lb * j / (nb + 1);
                }
            if ((rc = synth_set_name(ctx, s, m, "%s_%s", endname[e], barname[b])) ||
                (rc = synth_set_value(ctx, s, m, 0, "%s", endname[e])) ||
                (rc = synth_set_value(ctx, s, m, 1, "%s", barname[b])) ||
                (rc = synth_set_value(ctx, s, m, 2, "%.17g", Lb))) {
                elsa_synth_set_free(&s);
                return rc;
            }
        }
    s->genus = 0;
    s->boundary_loops = 0;
    snprintf(s->note, sizeof s->note,
             "4 barbells (round/box ends x bar 1.5/3): %d rings of %d, V %d F %d", nr, nt, V, F);
    *out = s;
    return ELSA_OK;
}
