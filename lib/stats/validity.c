/* elsa stats: validity of length vectors, and shrinking a step into the
 * valid set. */
#include "stats/validity.h"

#include <math.h>
#include <stdio.h>

void elsa_stats_validity_check(const elsa_topology *t, const double *L, elsa_stats_validity *v)
{
    v->nonpositive = 0;
    v->first_nonpositive = -1;
    v->min_length = INFINITY;
    v->bad_faces = 0;
    v->worst_face = -1;
    v->worst_excess = -INFINITY;
    for (int32_t e = 0; e < t->E; e++) {
        if (!(L[e] > 0) || !isfinite(L[e])) {
            if (v->first_nonpositive < 0)
                v->first_nonpositive = e;
            v->nonpositive++;
        }
        if (L[e] < v->min_length || isnan(L[e]))
            v->min_length = L[e];
    }
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *fe = t->face_edges + 3 * f;
        double a = L[fe[0]], b = L[fe[1]], c = L[fe[2]], excess;
        if (!(a > 0 && b > 0 && c > 0) || !isfinite(a + b + c)) {
            excess = INFINITY;
        } else {
            double hi = a > b ? (a > c ? a : c) : (b > c ? b : c);
            double rest = a + b + c - hi;
            excess = (hi - rest) / rest;
        }
        if (excess >= 0)
            v->bad_faces++;
        if (excess > v->worst_excess) {
            v->worst_excess = excess;
            v->worst_face = f;
        }
    }
    v->valid = v->nonpositive == 0 && v->bad_faces == 0;
}

void elsa_stats_validity_text(const elsa_stats_validity *v, char *buf, size_t size)
{
    if (v->valid) {
        snprintf(buf, size, "valid (smallest length %.4g; tightest face %d: margin %.3g%%)",
                 v->min_length, v->worst_face, -100 * v->worst_excess);
        return;
    }
    int w = 0;
    if (v->nonpositive)
        w = snprintf(buf, size, "%d length%s <= 0 or not finite (smallest %.4g, first at edge "
                     "%d)%s", v->nonpositive, v->nonpositive == 1 ? "" : "s", v->min_length,
                     v->first_nonpositive, v->bad_faces ? "; " : "");
    if (w < 0 || (size_t)w >= size)
        return;
    if (v->bad_faces) {
        if (isfinite(v->worst_excess))
            snprintf(buf + w, size - (size_t)w, "%d face%s violate%s the triangle inequality, "
                     "worst face %d: its longest side exceeds the sum of the other two by "
                     "%.3g%%", v->bad_faces, v->bad_faces == 1 ? "" : "s",
                     v->bad_faces == 1 ? "s" : "", v->worst_face,
                     100 * v->worst_excess);
        else
            snprintf(buf + w, size - (size_t)w, "%d face%s violate%s the triangle inequality "
                     "(face %d has a side <= 0)", v->bad_faces, v->bad_faces == 1 ? "" : "s",
                     v->bad_faces == 1 ? "s" : "", v->worst_face);
    }
}

int elsa_stats_shrink(elsa_context *ctx, const elsa_topology *t, const double *base,
                      const double *target, int max_halvings, double *L, double *step)
{
    elsa_stats_validity v;
    elsa_stats_validity_check(t, base, &v);
    if (!v.valid) {
        char text[400];
        elsa_stats_validity_text(&v, text, sizeof text);
        return elsa_error(ctx, ELSA_EINPUT, "shrink: the starting point is itself invalid: %s",
                          text);
    }
    double s = 1;
    for (int j = 0; j <= max_halvings; j++, s *= 0.5) {
        for (int32_t e = 0; e < t->E; e++)
            L[e] = base[e] + s * (target[e] - base[e]);
        elsa_stats_validity_check(t, L, &v);
        if (v.valid) {
            *step = s;
            return ELSA_OK;
        }
    }
    return elsa_error(ctx, ELSA_EINPUT, "shrink: still invalid after %d halvings of the step",
                      max_halvings);
}
