/* elsa synth: the set container, labels and writing. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synth_internal.h"

static char *dup_vprintf(elsa_context *ctx, const char *fmt, va_list ap)
{
    va_list aq;
    va_copy(aq, ap);
    int n = vsnprintf(NULL, 0, fmt, aq);
    va_end(aq);
    if (n < 0) {
        elsa_error(ctx, ELSA_EUSAGE, "bad format '%s'", fmt);
        return NULL;
    }
    char *p = elsa_malloc(ctx, (size_t)n + 1, 1);
    if (p)
        vsnprintf(p, (size_t)n + 1, fmt, ap);
    return p;
}

int synth_set_alloc(elsa_context *ctx, const char *kind, int32_t n, int32_t V, int32_t F,
                    int32_t n_keys, const char *const *keys, int precompute,
                    elsa_synth_set **out)
{
    if (n < 1 || V < 3 || F < 1 || n_keys < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: bad set size n %d V %d F %d", n, V, F);
    elsa_synth_set *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return ELSA_ENOMEM;
    snprintf(s->kind, sizeof s->kind, "%s", kind);
    s->n = n;
    s->V = V;
    s->F = F;
    s->n_keys = n_keys;
    s->faces = elsa_malloc(ctx, (size_t)F * 3, sizeof *s->faces);
    s->names = elsa_malloc(ctx, (size_t)n, sizeof *s->names);
    s->keys = elsa_malloc(ctx, (size_t)n_keys, sizeof *s->keys);
    s->values = elsa_malloc(ctx, (size_t)n * (size_t)n_keys, sizeof *s->values);
    s->priv = elsa_malloc(ctx, 1, sizeof *s->priv);
    if (!s->faces || !s->names || !s->keys || !s->values || !s->priv)
        goto fail;
    for (int32_t k = 0; k < n_keys; k++) {
        size_t len = strlen(keys[k]);
        if (!(s->keys[k] = elsa_malloc(ctx, len + 1, 1)))
            goto fail;
        memcpy(s->keys[k], keys[k], len + 1);
    }
    if (precompute &&
        !(s->priv->X_all = elsa_malloc(ctx, (size_t)n * (size_t)V * 3, sizeof(double))))
        goto fail;
    *out = s;
    return ELSA_OK;
fail:
    elsa_synth_set_free(&s);
    return ELSA_ENOMEM;
}

void elsa_synth_set_free(elsa_synth_set **sp)
{
    if (!sp || !*sp)
        return;
    elsa_synth_set *s = *sp;
    if (s->names)
        for (int32_t i = 0; i < s->n; i++)
            elsa_free(s->names[i]);
    if (s->keys)
        for (int32_t k = 0; k < s->n_keys; k++)
            elsa_free(s->keys[k]);
    if (s->values)
        for (int64_t i = 0; i < (int64_t)s->n * s->n_keys; i++)
            elsa_free(s->values[i]);
    if (s->priv) {
        elsa_free(s->priv->X_all);
        if (s->priv->free_state)
            s->priv->free_state(s->priv->state);
        elsa_free(s->priv);
    }
    elsa_free(s->names);
    elsa_free(s->keys);
    elsa_free(s->values);
    elsa_free(s->faces);
    elsa_free(s);
    *sp = NULL;
}

int synth_set_name(elsa_context *ctx, elsa_synth_set *s, int32_t i, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *p = dup_vprintf(ctx, fmt, ap);
    va_end(ap);
    if (!p)
        return elsa_context_status(ctx) ? elsa_context_status(ctx) : ELSA_ENOMEM;
    elsa_free(s->names[i]);
    s->names[i] = p;
    return ELSA_OK;
}

int synth_set_value(elsa_context *ctx, elsa_synth_set *s, int32_t i, int32_t k, const char *fmt,
                    ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *p = dup_vprintf(ctx, fmt, ap);
    va_end(ap);
    if (!p)
        return elsa_context_status(ctx) ? elsa_context_status(ctx) : ELSA_ENOMEM;
    size_t at = (size_t)i * (size_t)s->n_keys + (size_t)k;
    elsa_free(s->values[at]);
    s->values[at] = p;
    return ELSA_OK;
}

int elsa_synth_set_positions(elsa_context *ctx, const elsa_synth_set *s, int32_t i, double *X)
{
    if (!s || !X || i < 0 || i >= s->n)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: mesh %d out of range [0, %d)", i,
                          s ? s->n : 0);
    if (s->priv->positions)
        return s->priv->positions(ctx, s, i, X);
    memcpy(X, s->priv->X_all + (size_t)i * (size_t)s->V * 3, sizeof(double) * 3 * (size_t)s->V);
    return ELSA_OK;
}

int elsa_synth_set_mesh(elsa_context *ctx, const elsa_synth_set *s, int32_t i, elsa_mesh **out)
{
    if (!s || i < 0 || i >= s->n)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: mesh %d out of range", i);
    elsa_mesh *m = NULL;
    int rc = elsa_mesh_alloc(ctx, s->V, s->F, &m);
    if (rc)
        return rc;
    memcpy(m->faces, s->faces, sizeof(int32_t) * 3 * (size_t)s->F);
    if ((rc = elsa_synth_set_positions(ctx, s, i, m->X))) {
        elsa_mesh_free(&m);
        return rc;
    }
    *out = m;
    return ELSA_OK;
}

const char *elsa_synth_set_label(const elsa_synth_set *s, int32_t i, const char *key)
{
    if (!s || i < 0 || i >= s->n)
        return NULL;
    if (!strcmp(key, "name"))
        return s->names[i];
    for (int32_t k = 0; k < s->n_keys; k++)
        if (!strcmp(s->keys[k], key))
            return s->values[(size_t)i * (size_t)s->n_keys + (size_t)k];
    return NULL;
}

const char *elsa_synth_format_name(int format)
{
    switch (format) {
    case ELSA_SYNTH_PLY: return "ply";
    case ELSA_SYNTH_OBJ: return "obj";
    case ELSA_SYNTH_OFF: return "off";
    default: return NULL;
    }
}

int elsa_synth_write_mesh(elsa_context *ctx, const elsa_synth_set *s, int32_t i,
                          const char *dir, int format)
{
    const char *ext = elsa_synth_format_name(format);
    if (!ext)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: unknown format %d", format);
    if (!s || i < 0 || i >= s->n)
        return elsa_error(ctx, ELSA_EUSAGE, "synth: mesh %d out of range", i);
    size_t len = strlen(dir) + strlen(s->names[i]) + 8;
    char *path = elsa_malloc(ctx, len, 1);
    double *X = elsa_malloc(ctx, (size_t)s->V * 3, sizeof *X);
    int rc = ELSA_ENOMEM;
    if (path && X) {
        snprintf(path, len, "%s/%s.%s", dir, s->names[i], ext);
        rc = elsa_synth_set_positions(ctx, s, i, X);
        if (!rc) {
            elsa_mesh m = {s->V, s->F, X, s->faces};
            elsa_mesh_file_write_options wo = elsa_mesh_file_write_options_default();
            wo.binary = format == ELSA_SYNTH_PLY;
            wo.precision = 17;
            rc = elsa_mesh_write(ctx, path, &m, &wo);
        }
    }
    elsa_free(path);
    elsa_free(X);
    return rc;
}

static void csv_field(FILE *f, const char *v)
{
    if (!v)
        v = "";
    if (!strpbrk(v, ",\"\n\r")) {
        fputs(v, f);
        return;
    }
    fputc('"', f);
    for (; *v; v++) {
        if (*v == '"')
            fputc('"', f);
        fputc(*v, f);
    }
    fputc('"', f);
}

int elsa_synth_write_labels(elsa_context *ctx, const elsa_synth_set *s, const char *dir)
{
    char path[4096];
    if (snprintf(path, sizeof path, "%s/labels.csv", dir) >= (int)sizeof path)
        return elsa_error(ctx, ELSA_EIO, "%s: path too long", dir);
    FILE *f = fopen(path, "w");
    if (!f)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot create: %s", path, strerror(errno));
    fputs("name", f);
    for (int32_t k = 0; k < s->n_keys; k++) {
        fputc(',', f);
        csv_field(f, s->keys[k]);
    }
    fputc('\n', f);
    for (int32_t i = 0; i < s->n; i++) {
        csv_field(f, s->names[i]);
        for (int32_t k = 0; k < s->n_keys; k++) {
            fputc(',', f);
            csv_field(f, s->values[(size_t)i * (size_t)s->n_keys + (size_t)k]);
        }
        fputc('\n', f);
    }
    int bad = ferror(f);
    if (fclose(f) || bad)
        return elsa_error(ctx, ELSA_EIO, "%s: write failed", path);
    return ELSA_OK;
}

/* ---- shared builders ---- */

void synth_tube_faces(int32_t nr, int32_t nt, int32_t *T)
{
    int32_t f = 0, last = 1 + nr * nt;
#define RV(j, k) (1 + (j) * nt + ((k) % nt))
    for (int32_t k = 0; k < nt; k++) { /* first pole: normal along -axis */
        T[3 * f] = 0, T[3 * f + 1] = RV(0, k + 1), T[3 * f + 2] = RV(0, k);
        f++;
    }
    for (int32_t j = 0; j + 1 < nr; j++)
        for (int32_t k = 0; k < nt; k++) {
            int32_t a = RV(j, k), b = RV(j, k + 1), c = RV(j + 1, k + 1), d = RV(j + 1, k);
            T[3 * f] = a, T[3 * f + 1] = b, T[3 * f + 2] = c;
            f++;
            T[3 * f] = a, T[3 * f + 1] = c, T[3 * f + 2] = d;
            f++;
        }
    for (int32_t k = 0; k < nt; k++) {
        T[3 * f] = last, T[3 * f + 1] = RV(nr - 1, k), T[3 * f + 2] = RV(nr - 1, k + 1);
        f++;
    }
#undef RV
}

void synth_arc_bend(double x0, double len, double angle, const double *p, double *q)
{
    double x = p[0], y = p[1], z = p[2];
    if (angle == 0.0 || x <= x0) {
        q[0] = x, q[1] = y, q[2] = z;
        return;
    }
    double rho = len / angle, t = fmin(x - x0, len), th = t / rho;
    /* centre of curvature at (x0, rho); a fibre at height y has radius rho - y */
    double px = x0 + (rho - y) * sin(th), py = rho - (rho - y) * cos(th);
    if (x - x0 > len) {
        double rest = x - x0 - len;
        px += rest * cos(angle);
        py += rest * sin(angle);
    }
    q[0] = px, q[1] = py, q[2] = z;
}

double synth_max_rel_change(int32_t F, const int32_t *T, const double *A, const double *B)
{
    double worst = 0;
    for (int32_t f = 0; f < F; f++)
        for (int k = 0; k < 3; k++) {
            int32_t a = T[3 * f + k], b = T[3 * f + (k + 1) % 3];
            double la = 0, lb = 0;
            for (int d = 0; d < 3; d++) {
                double u = A[3 * a + d] - A[3 * b + d], v = B[3 * a + d] - B[3 * b + d];
                la += u * u;
                lb += v * v;
            }
            worst = fmax(worst, fabs(sqrt(lb) / sqrt(la) - 1.0));
        }
    return worst;
}
