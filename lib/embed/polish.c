/* elsa embed: Levenberg-Marquardt polish of positions to target lengths. */
#include "embed/polish.h"

#include <math.h>
#include <string.h>

#include "linalg/spd.h"

struct elsa_polisher {
    const elsa_topology *t;
    elsa_spd *spd;
    int64_t *eslot;   /* E x 9: (3a+i, 3b+j) */
    int64_t *vslot;   /* V x 9: (3v+i, 3v+j) */
    double *x0, *g, *step, *trial;
};

elsa_polish_options elsa_polish_options_default(void)
{
    elsa_polish_options o = {30, 0.1, 3, 0.0, 0.0};
    return o;
}

void elsa_polisher_free(elsa_polisher **p)
{
    if (!p || !*p)
        return;
    elsa_polisher *q = *p;
    elsa_spd_free(&q->spd);
    elsa_free(q->eslot);
    elsa_free(q->vslot);
    elsa_free(q->x0);
    elsa_free(q->g);
    elsa_free(q->step);
    elsa_free(q->trial);
    elsa_free(q);
    *p = NULL;
}

int elsa_polisher_alloc(elsa_context *ctx, const elsa_topology *t, elsa_polisher **out)
{
    elsa_polisher *p = elsa_malloc(ctx, 1, sizeof *p);
    if (!p)
        return ELSA_ENOMEM;
    p->t = t;
    const int32_t n = 3 * t->V;
    int64_t npairs = 9 * (int64_t)t->E + 9 * (int64_t)t->V;
    int32_t *pairs = elsa_malloc(ctx, (size_t)npairs * 2, sizeof *pairs);
    int rc = pairs ? ELSA_OK : ELSA_ENOMEM;
    int64_t k = 0;
    for (int32_t e = 0; !rc && e < t->E; e++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                pairs[2 * k] = 3 * t->edges[2 * e] + i;
                pairs[2 * k + 1] = 3 * t->edges[2 * e + 1] + j;
                k++;
            }
    for (int32_t v = 0; !rc && v < t->V; v++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                pairs[2 * k] = 3 * v + i;
                pairs[2 * k + 1] = 3 * v + j;
                k++;
            }
    int32_t *cp = NULL, *ri = NULL;
    if (!rc)
        rc = elsa_spd_pattern(ctx, n, npairs, pairs, &cp, &ri);
    elsa_free(pairs);
    if (!rc)
        rc = elsa_spd_alloc_blocked(ctx, n, 3, cp, ri, &p->spd); /* 3 x 3 per vertex pair */
    elsa_free(cp);
    elsa_free(ri);
    if (!rc) {
        p->eslot = elsa_malloc(ctx, (size_t)t->E * 9, sizeof(int64_t));
        p->vslot = elsa_malloc(ctx, (size_t)t->V * 9, sizeof(int64_t));
        p->x0 = elsa_malloc(ctx, (size_t)n, sizeof(double));
        p->g = elsa_malloc(ctx, (size_t)n, sizeof(double));
        p->step = elsa_malloc(ctx, (size_t)n, sizeof(double));
        p->trial = elsa_malloc(ctx, (size_t)n, sizeof(double));
        if (!p->eslot || !p->vslot || !p->x0 || !p->g || !p->step || !p->trial)
            rc = ELSA_ENOMEM;
    }
    for (int32_t e = 0; !rc && e < t->E; e++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                p->eslot[9 * e + 3 * i + j] =
                    elsa_spd_slot(p->spd, 3 * t->edges[2 * e] + i, 3 * t->edges[2 * e + 1] + j);
    for (int32_t v = 0; !rc && v < t->V; v++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                p->vslot[9 * v + 3 * i + j] = elsa_spd_slot(p->spd, 3 * v + i, 3 * v + j);
    if (rc) {
        elsa_polisher_free(&p);
        return rc;
    }
    *out = p;
    return ELSA_OK;
}

/* f(x) with the proximal term; *maxr receives max_e |r_e| (max_rel). */
static double objective(const elsa_polisher *p, const double *L, const double *X, double prox,
                        double *maxr)
{
    const elsa_topology *t = p->t;
    double f = 0, m = 0;
    for (int32_t e = 0; e < t->E; e++) {
        const double *a = X + 3 * t->edges[2 * e], *b = X + 3 * t->edges[2 * e + 1];
        double d0 = b[0] - a[0], d1 = b[1] - a[1], d2 = b[2] - a[2];
        double r = (sqrt(d0 * d0 + d1 * d1 + d2 * d2) - L[e]) / L[e];
        f += r * r;
        m = fmax(m, fabs(r));
    }
    for (int32_t i = 0; i < 3 * t->V; i++)
        f += prox * (X[i] - p->x0[i]) * (X[i] - p->x0[i]);
    *maxr = m;
    return f;
}

/* Gradient and Gauss-Newton matrix at X.  Returns f. */
static double linearise(elsa_polisher *p, const double *L, const double *X, double prox)
{
    const elsa_topology *t = p->t;
    double *A = elsa_spd_values(p->spd);
    memset(A, 0, sizeof(double) * (size_t)elsa_spd_nnz(p->spd));
    memset(p->g, 0, sizeof(double) * 3 * (size_t)t->V);
    double f = 0;
    for (int32_t e = 0; e < t->E; e++) {
        int32_t va = t->edges[2 * e], vb = t->edges[2 * e + 1];
        const double *a = X + 3 * va, *b = X + 3 * vb;
        double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        double r = (l - L[e]) / L[e];
        f += r * r;
        double u[3] = {0, 0, 0};
        if (l > 0)
            for (int i = 0; i < 3; i++)
                u[i] = d[i] / (l * L[e]); /* dr/dx_b; dr/dx_a = -u */
        for (int i = 0; i < 3; i++) {
            p->g[3 * vb + i] += u[i] * r;
            p->g[3 * va + i] -= u[i] * r;
            for (int j = 0; j < 3; j++) {
                double h = u[i] * u[j];
                A[p->eslot[9 * e + 3 * i + j]] -= h;
                if (j >= i) {
                    A[p->vslot[9 * va + 3 * i + j]] += h;
                    A[p->vslot[9 * vb + 3 * i + j]] += h;
                }
            }
        }
    }
    for (int32_t v = 0; v < t->V; v++)
        for (int i = 0; i < 3; i++) {
            A[p->vslot[9 * v + 4 * i]] += prox;
            p->g[3 * v + i] += prox * (X[3 * v + i] - p->x0[3 * v + i]);
            f += prox * (X[3 * v + i] - p->x0[3 * v + i]) * (X[3 * v + i] - p->x0[3 * v + i]);
        }
    return f;
}

int elsa_polish(elsa_context *ctx, elsa_polisher *p, const double *L, double *X,
                const elsa_polish_options *opts, elsa_polish_report *report)
{
    const elsa_polish_options o = opts ? *opts : elsa_polish_options_default();
    const elsa_topology *t = p->t;
    const int32_t n = 3 * t->V;
    elsa_polish_report rep = {0};
    double t0 = elsa_now(), Lbar = 0;
    for (int32_t e = 0; e < t->E; e++)
        Lbar += L[e];
    Lbar /= t->E;
    const double prox = o.lambda / (Lbar * Lbar);
    memcpy(p->x0, X, sizeof(double) * (size_t)n);
    double f = linearise(p, L, X, prox);
    rep.objective_initial = f;
    double hist[16];
    hist[0] = f;
    double mu = 1e-3, nu = 2; /* relative to the O(1/L^2) diagonal scale */
    double dscale = 1.0 / (Lbar * Lbar);
    int rc = ELSA_OK;
    while (rep.iterations < o.max_iterations) {
        rc = elsa_spd_factor(ctx, p->spd, mu * dscale);
        rep.factorizations++;
        if (rc == ELSA_ENUMERIC) {
            elsa_context_clear(ctx);
            rc = ELSA_OK;
            mu *= 10;
            if (mu > 1e10)
                break;
            continue;
        }
        if (rc)
            break;
        rc = elsa_spd_solve(ctx, p->spd, 1, p->g, p->step);
        if (rc)
            break;
        for (int32_t i = 0; i < n; i++)
            p->trial[i] = X[i] - p->step[i];
        double maxr = 0, fn = objective(p, L, p->trial, prox, &maxr);
        if (fn < f) {
            double decrease = f - fn;
            memcpy(X, p->trial, sizeof(double) * (size_t)n);
            rep.iterations++;
            mu = fmax(mu / 3, 1e-12);
            nu = 2;
            f = linearise(p, L, X, prox);
            hist[rep.iterations % 16] = f;
            int w = o.stall_window > 15 ? 15 : o.stall_window;
            if (decrease <= 1e-15 * f || f < 1e-28 || maxr <= o.max_rel_target ||
                (w > 0 && rep.iterations >= w && f > (1 - o.stall_tol) * hist[(rep.iterations - w) % 16]))
                break;
        } else {
            mu *= nu;
            nu *= 2;
            if (mu > 1e10)
                break;
        }
    }
    rep.objective = f;
    rep.seconds = elsa_now() - t0;
    if (report)
        *report = rep;
    return rc;
}
