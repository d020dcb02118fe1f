/* elsa stats: validity of length vectors, and shrinking a step into the
 * valid set. */
#include "stats/validity.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "interp/clamp.h"

#include "mesh/geometry.h"

void elsa_stats_validity_check(const elsa_topology *t, const double *L, elsa_stats_validity *v)
{
    v->nonpositive = 0;
    v->first_nonpositive = -1;
    v->min_length = INFINITY;
    v->bad_faces = 0;
    v->worst_face = -1;
    v->worst_excess = -INFINITY;
    for (int32_t e = 0; e < t->E; e++) {
        if (!elsa_length_ok(L[e])) {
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
        w = snprintf(buf, size, "%d length%s outside [%g, %g] (smallest %.4g, first at edge "
                     "%d)%s", v->nonpositive, v->nonpositive == 1 ? "" : "s", ELSA_LENGTH_MIN,
                     ELSA_LENGTH_MAX, v->min_length, v->first_nonpositive,
                     v->bad_faces ? "; " : "");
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

/* Clamps L: lengths that are not positive raised to their floor, then the
 * faces (interp/clamp.h). */
static int fix_clamp(elsa_context *ctx, const elsa_topology *t, const double *floor, double *L,
                     const char *text, char *note, size_t note_size)
{
    int32_t raised = 0;
    for (int32_t e = 0; floor && e < t->E; e++)
        if (!(L[e] > 0) && floor[e] > 0 && isfinite(floor[e])) {
            L[e] = floor[e];
            raised++;
        }
    elsa_clamp_report cr;
    int rc = elsa_interp_clamp(ctx, t, L, 1e-3, &cr);
    if (rc)
        return rc;
    raised += cr.nonpositive;
    snprintf(note, note_size, "%s; clamped %d face%s (%d edge%s shortened, %d length%s raised)",
             text, cr.clamped_faces, cr.clamped_faces == 1 ? "" : "s", cr.clamped_edges,
             cr.clamped_edges == 1 ? "" : "s", raised, raised == 1 ? "" : "s");
    return ELSA_OK;
}

static int fix_shrink(elsa_context *ctx, const elsa_topology *t, const double *base, double *L,
                      const char *text, char *note, size_t note_size)
{
    double *target = elsa_malloc(ctx, (size_t)t->E, sizeof *target);
    if (!target)
        return ELSA_ENOMEM;
    memcpy(target, L, sizeof(double) * (size_t)t->E);
    double step = 0;
    int rc = elsa_stats_shrink(ctx, t, base, target, 40, L, &step);
    elsa_free(target);
    if (rc)
        return elsa_error_prefix(ctx, "%s; ", text);
    snprintf(note, note_size, "%s; step shrunk to %.6g of the way", text, step);
    return ELSA_OK;
}

int elsa_stats_fix_lengths(elsa_context *ctx, const elsa_topology *t, const double *base,
                           const double *floor, double *L, int fix, char *note, size_t note_size)
{
    if (fix != ELSA_STATS_FIX_FAIL && fix != ELSA_STATS_FIX_CLAMP && fix != ELSA_STATS_FIX_SHRINK)
        return elsa_error(ctx, ELSA_EUSAGE, "fix lengths: unknown remedy %d", fix);
    if (fix == ELSA_STATS_FIX_SHRINK && !base)
        return elsa_error(ctx, ELSA_EUSAGE, "fix lengths: shrinking needs a base shape");
    elsa_stats_validity v;
    elsa_stats_validity_check(t, L, &v);
    if (note_size)
        note[0] = '\0';
    if (v.valid)
        return ELSA_OK;
    char text[600];
    elsa_stats_validity_text(&v, text, sizeof text);
    if (fix == ELSA_STATS_FIX_FAIL)
        return elsa_error(ctx, ELSA_EINPUT, "the lengths leave the valid set: %s", text);
    if (fix == ELSA_STATS_FIX_CLAMP)
        return fix_clamp(ctx, t, floor, L, text, note, note_size);
    return fix_shrink(ctx, t, base, L, text, note, note_size);
}
