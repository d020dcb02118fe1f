/* elsa interp: clamping lengths back inside the triangle inequalities. */
#include "interp/clamp.h"

#include <math.h>

static int face_bad(const double *L, const int32_t *fe)
{
    double a = L[fe[0]], b = L[fe[1]], c = L[fe[2]];
    return !(a < b + c && b < a + c && c < a + b);
}

int elsa_interp_clamp(elsa_context *ctx, const elsa_topology *t, double *L, double margin,
                      elsa_clamp_report *report)
{
    if (!(margin > 0 && margin < 0.5))
        return elsa_error(ctx, ELSA_EUSAGE, "clamp: margin %g not in (0, 0.5)", margin);
    elsa_clamp_report r = {0, -1, 0, 0, 0, 0};
    double sum = 0;
    int32_t npos = 0;
    for (int32_t e = 0; e < t->E; e++)
        if (L[e] > 0 && isfinite(L[e])) {
            sum += L[e];
            npos++;
        }
    if (npos == 0)
        return elsa_error(ctx, ELSA_EINPUT, "clamp: no edge has a positive length");
    double floor_len = margin * sum / npos;
    for (int32_t e = 0; e < t->E; e++)
        if (!(L[e] > 0) || !isfinite(L[e])) {
            L[e] = floor_len;
            r.nonpositive++;
        }
    for (int32_t f = 0; f < t->F; f++)
        if (face_bad(L, t->face_edges + 3 * f)) {
            if (r.first_bad_face < 0)
                r.first_bad_face = f;
            r.bad_faces++;
        }
    uint8_t *face_mark = elsa_malloc(ctx, (size_t)t->F, 1);
    uint8_t *edge_mark = elsa_malloc(ctx, (size_t)t->E, 1);
    if (!face_mark || !edge_mark) {
        elsa_free(face_mark);
        elsa_free(edge_mark);
        return ELSA_ENOMEM;
    }
    int changed = 1;
    while (changed && r.passes < 1000) {
        changed = 0;
        r.passes++;
        for (int32_t f = 0; f < t->F; f++) {
            const int32_t *fe = t->face_edges + 3 * f;
            /* sort the sides: lo <= mid <= hi (edge ids) */
            int32_t lo = fe[0], mid = fe[1], hi = fe[2], tmp;
            if (L[lo] > L[mid]) { tmp = lo; lo = mid; mid = tmp; }
            if (L[mid] > L[hi]) { tmp = mid; mid = hi; hi = tmp; }
            if (L[lo] > L[mid]) { tmp = lo; lo = mid; mid = tmp; }
            if (L[hi] < L[lo] + L[mid])
                continue;
            double c = fmax(L[mid], (1 - margin) * (L[lo] + L[mid]));
            if (c < L[hi]) {
                L[hi] = c;
                changed = 1;
            }
            if (!face_mark[f]) {
                face_mark[f] = 1;
                r.clamped_faces++;
            }
            if (!edge_mark[hi]) {
                edge_mark[hi] = 1;
                r.clamped_edges++;
            }
        }
    }
    elsa_free(face_mark);
    elsa_free(edge_mark);
    int32_t still = 0;
    for (int32_t f = 0; f < t->F; f++)
        still += face_bad(L, t->face_edges + 3 * f);
    if (report)
        *report = r;
    if (still)
        return elsa_error(ctx, ELSA_EINPUT,
                          "clamp: %d face%s still violate%s the triangle inequality after %d "
                          "pass%s",
                          still, still == 1 ? "" : "s", still == 1 ? "s" : "", r.passes,
                          r.passes == 1 ? "" : "es");
    return ELSA_OK;
}
