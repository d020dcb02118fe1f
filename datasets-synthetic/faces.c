/* elsa synth: face-like open surfaces with known identity and expression.
 *
 * The lattice: the hexagon of hexagonal-lattice points (q, r) with
 * max(|q|, |r|, |q + r|) <= k (V = 3k(k+1) + 1, equilateral triangles),
 * pushed radially onto the unit disk (u, v).  The disk is mapped by inverse
 * stereographic projection (conformal, so triangles keep their shape) onto
 * the front of a sphere and scaled to the head ellipsoid; smooth Gaussian
 * features (nose, eye sockets, brow, cheeks, lips, chin) are added, their
 * sizes set by the identity parameters, then the expression displacements. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synth_internal.h"

typedef struct faces_state {
    double *uv;                    /* V x 2 disk coordinates */
    elsa_synth_face_params *params;/* per subject */
    double *intensity;             /* subjects x 3: intensity per expression (0 neutral) */
    int expr[3];                   /* the expressions generated, in order */
    int n_expr;
} faces_state;

static void free_faces_state(void *p)
{
    faces_state *st = p;
    if (!st)
        return;
    elsa_free(st->uv);
    elsa_free(st->params);
    elsa_free(st->intensity);
    elsa_free(st);
}

const char *elsa_synth_expression_name(int e)
{
    static const char *const names[3] = {"neutral", "happy", "angry"};
    return e >= 0 && e < 3 ? names[e] : NULL;
}

int elsa_synth_expression_parse(const char *name)
{
    for (int e = 0; e < 3; e++)
        if (!strcmp(name, elsa_synth_expression_name(e)))
            return e;
    return -1;
}

elsa_synth_faces_options elsa_synth_faces_options_default(void)
{
    elsa_synth_faces_options o = {.seed = 1, .subjects = 10, .vertices = 10000,
                                  .expressions = 7u, .intensity_min = 0.5,
                                  .intensity_max = 1.0};
    return o;
}

/* exp(-((u - u0)^2 / su^2 + (v - v0)^2 / sv^2) / 2) */
static inline double bump(double u, double v, double u0, double v0, double su, double sv)
{
    double a = (u - u0) / su, b = (v - v0) / sv, q = a * a + b * b;
    return q > 40 ? 0 : exp(-0.5 * q);
}

static void face_point(double u, double v, const elsa_synth_face_params *p, int expression,
                       double t, double *x)
{
    /* base: inverse stereographic projection of the scaled disk, then the head ellipsoid */
    double X = 0.85 * u, Y = 0.85 * v, q = X * X + Y * Y, den = 1.0 / (1.0 + q);
    double W = 0.8 * (1.0 + 0.06 * p->width), H = 1.05, D = 0.9;
    x[0] = W * 2 * X * den, x[1] = H * 2 * Y * den, x[2] = D * (1 - q) * den;
    double au = fabs(u), sx = u < 0 ? -1 : 1;
    double dz = 0, dx = 0, dy = 0;
    /* identity features */
    dz += 0.16 * (1 + 0.25 * p->nose) * bump(u, v, 0, 0.0, 0.11, 0.22 * (1 + 0.08 * p->nose));
    dz += 0.07 * (1 + 0.25 * p->nose) * bump(u, v, 0, -0.18, 0.09, 0.08);
    dz += -0.07 * bump(au, v, 0.32, 0.16, 0.13, 0.1);
    dz += (0.045 + 0.015 * p->brow) * bump(au, v, 0.3, 0.33, 0.17, 0.08);
    dz += (0.04 + 0.02 * p->cheeks) * bump(au, v, 0.42, -0.18, 0.16, 0.14);
    dz += 0.035 * bump(u, v, 0, -0.4, 0.14, 0.055) + 0.03 * bump(u, v, 0, -0.5, 0.12, 0.055);
    double gc = bump(u, v, 0, -0.74, 0.16, 0.1);
    dz += (0.05 + 0.025 * p->chin) * gc;
    dy += -0.02 * p->chin * gc;
    /* expressions */
    if (expression == ELSA_SYNTH_HAPPY) {
        double g = bump(au, v, 0.2, -0.45, 0.09, 0.08); /* mouth corners: out, up, back */
        dx += sx * 0.03 * t * g, dy += 0.05 * t * g, dz += -0.035 * t * g;
        g = bump(au, v, 0.4, -0.2, 0.15, 0.12); /* cheeks raised */
        dy += 0.035 * t * g, dz += 0.025 * t * g;
    } else if (expression == ELSA_SYNTH_ANGRY) {
        double g = bump(au, v, 0.17, 0.3, 0.1, 0.08); /* inner brows: down and together */
        dx += -sx * 0.03 * t * g, dy += -0.045 * t * g, dz += 0.01 * t * g;
        g = bump(au, v, 0.38, 0.32, 0.12, 0.08);
        dy += -0.02 * t * g;
        g = bump(u, v, 0, -0.45, 0.18, 0.09); /* mouth pressed: lips together and back */
        dy += -0.3 * t * (v + 0.45) * g, dz += -0.02 * t * g;
    }
    x[0] += dx, x[1] += dy, x[2] += dz;
}

static int faces_check(elsa_context *ctx, const elsa_synth_set *s)
{
    if (!s || strcmp(s->kind, "faces") || !s->priv->state)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: not a faces set");
    return ELSA_OK;
}

int elsa_synth_face_shape(elsa_context *ctx, const elsa_synth_set *s,
                          const elsa_synth_face_params *p, int expression, double intensity,
                          double *X)
{
    int rc = faces_check(ctx, s);
    if (rc)
        return rc;
    if (!elsa_synth_expression_name(expression))
        return elsa_error(ctx, ELSA_EUSAGE, "synth: unknown expression %d", expression);
    const faces_state *st = s->priv->state;
    for (int32_t v = 0; v < s->V; v++)
        face_point(st->uv[2 * v], st->uv[2 * v + 1], p, expression, intensity, X + 3 * v);
    return ELSA_OK;
}

static int faces_positions(elsa_context *ctx, const elsa_synth_set *s, int32_t i, double *X)
{
    const faces_state *st = s->priv->state;
    int32_t subj = i / st->n_expr;
    int e = st->expr[i % st->n_expr];
    return elsa_synth_face_shape(ctx, s, &st->params[subj], e, st->intensity[3 * subj + e], X);
}

int elsa_synth_faces(elsa_context *ctx, const elsa_synth_faces_options *opts,
                     elsa_synth_set **out)
{
    elsa_synth_faces_options o = opts ? *opts : elsa_synth_faces_options_default();
    if (o.subjects < 1 || o.subjects > 100000)
        return elsa_error(ctx, ELSA_EUSAGE, "subjects %d out of range [1, 100000]", o.subjects);
    if (o.vertices < 19 || o.vertices > 200000)
        return elsa_error(ctx, ELSA_EUSAGE, "vertices %d out of range [19, 200000]",
                          o.vertices);
    if ((o.expressions & 7u) == 0 || (o.expressions & ~7u))
        return elsa_error(ctx, ELSA_EUSAGE, "expressions: choose from neutral, happy, angry");
    if (!(o.intensity_min >= 0 && o.intensity_min <= o.intensity_max && o.intensity_max <= 2))
        return elsa_error(ctx, ELSA_EUSAGE, "intensity range [%g, %g] not within [0, 2]",
                          o.intensity_min, o.intensity_max);
    int32_t k = (int32_t)lround((-3.0 + sqrt(9.0 + 12.0 * (o.vertices - 1))) / 6.0);
    if (k < 2)
        k = 2;
    int32_t V = 3 * k * (k + 1) + 1, F = 6 * k * k;
    int ne = 0, expr[3];
    for (int e = 0; e < 3; e++)
        if (o.expressions & (1u << e))
            expr[ne++] = e;
    static const char *const keys[] = {"subject", "expression", "intensity", "width",
                                       "nose",    "chin",       "cheeks",    "brow"};
    elsa_synth_set *s = NULL;
    int rc = synth_set_alloc(ctx, "faces", o.subjects * ne, V, F, 8, keys, 0, &s);
    if (rc)
        return rc;
    faces_state *st = elsa_malloc(ctx, 1, sizeof *st);
    if (!st) {
        elsa_synth_set_free(&s);
        return ELSA_ENOMEM;
    }
    s->priv->state = st;
    s->priv->free_state = free_faces_state;
    s->priv->positions = faces_positions;
    memcpy(st->expr, expr, sizeof expr);
    st->n_expr = ne;
    st->uv = elsa_malloc(ctx, (size_t)V * 2, sizeof *st->uv);
    st->params = elsa_malloc(ctx, (size_t)o.subjects, sizeof *st->params);
    st->intensity = elsa_malloc(ctx, (size_t)o.subjects * 3, sizeof *st->intensity);
    int32_t *id = elsa_malloc(ctx, (size_t)(2 * k + 1) * (size_t)(2 * k + 1), sizeof *id);
    if (!st->uv || !st->params || !st->intensity || !id) {
        elsa_free(id);
        elsa_synth_set_free(&s);
        return ELSA_ENOMEM;
    }
    /* lattice vertices, row by row (r from bottom to top) */
    const double h = sqrt(3.0) / 2;
    int32_t nv = 0, nf = 0;
#define ID(q, r) id[((r) + k) * (2 * k + 1) + ((q) + k)]
    for (int32_t r = -k; r <= k; r++)
        for (int32_t q = -k; q <= k; q++) {
            int32_t m = abs(q) > abs(r) ? abs(q) : abs(r);
            if (abs(q + r) > m)
                m = abs(q + r);
            if (m > k) {
                ID(q, r) = -1;
                continue;
            }
            double x = q + 0.5 * r, y = h * r, len = sqrt(x * x + y * y), sc = 0;
            if (len > 0) { /* continuous hexagon norm of (x, y) over the Euclidean norm */
                double n1 = fabs(x * h + y * 0.5), n2 = fabs(y), n3 = fabs(-x * h + y * 0.5);
                double hex = fmax(n1, fmax(n2, n3)) / h;
                sc = hex / len / k;
            }
            st->uv[2 * nv] = x * sc, st->uv[2 * nv + 1] = y * sc;
            ID(q, r) = nv++;
        }
    for (int32_t r = -k; r < k; r++)
        for (int32_t q = -k; q <= k; q++) {
            if (q + 1 <= k && ID(q, r) >= 0 && ID(q + 1, r) >= 0 && ID(q, r + 1) >= 0) {
                int32_t *t = s->faces + 3 * nf++;
                t[0] = ID(q, r), t[1] = ID(q + 1, r), t[2] = ID(q, r + 1);
            }
            if (q + 1 <= k && ID(q + 1, r) >= 0 && ID(q + 1, r + 1) >= 0 && ID(q, r + 1) >= 0) {
                int32_t *t = s->faces + 3 * nf++;
                t[0] = ID(q + 1, r), t[1] = ID(q + 1, r + 1), t[2] = ID(q, r + 1);
            }
        }
#undef ID
    elsa_free(id);
    if (nv != V || nf != F) {
        elsa_synth_set_free(&s);
        return elsa_error(ctx, ELSA_ENUMERIC, "synth faces: lattice has V %d F %d, expected %d %d",
                          nv, nf, V, F);
    }
    /* subjects: the same draws whatever expressions are chosen */
    elsa_rng rng;
    elsa_rng_seed(&rng, o.seed);
    for (int32_t j = 0; j < o.subjects; j++) {
        elsa_synth_face_params *p = &st->params[j];
        p->width = elsa_rng_normal(&rng);
        p->nose = elsa_rng_normal(&rng);
        p->chin = elsa_rng_normal(&rng);
        p->cheeks = elsa_rng_normal(&rng);
        p->brow = elsa_rng_normal(&rng);
        st->intensity[3 * j] = 0;
        for (int e = 1; e < 3; e++)
            st->intensity[3 * j + e] =
                o.intensity_min + (o.intensity_max - o.intensity_min) * elsa_rng_uniform(&rng);
    }
    for (int32_t i = 0; i < s->n && !rc; i++) {
        int32_t j = i / ne;
        int e = expr[i % ne];
        const elsa_synth_face_params *p = &st->params[j];
        const char *en = elsa_synth_expression_name(e);
        if (!(rc = synth_set_name(ctx, s, i, "s%04d_%s", j, en)) &&
            !(rc = synth_set_value(ctx, s, i, 0, "s%04d", j)) &&
            !(rc = synth_set_value(ctx, s, i, 1, "%s", en)) &&
            !(rc = synth_set_value(ctx, s, i, 2, "%.17g", st->intensity[3 * j + e])) &&
            !(rc = synth_set_value(ctx, s, i, 3, "%.17g", p->width)) &&
            !(rc = synth_set_value(ctx, s, i, 4, "%.17g", p->nose)) &&
            !(rc = synth_set_value(ctx, s, i, 5, "%.17g", p->chin)) &&
            !(rc = synth_set_value(ctx, s, i, 6, "%.17g", p->cheeks)))
            rc = synth_set_value(ctx, s, i, 7, "%.17g", p->brow);
    }
    if (rc) {
        elsa_synth_set_free(&s);
        return rc;
    }
    s->genus = 0;
    s->boundary_loops = 1;
    snprintf(s->note, sizeof s->note,
             "%d faces (%d subject%s x %d expression%s), hexagonal lattice k %d: V %d F %d",
             s->n, o.subjects, o.subjects == 1 ? "" : "s", ne, ne == 1 ? "" : "s", k, V, F);
    *out = s;
    return ELSA_OK;
}
