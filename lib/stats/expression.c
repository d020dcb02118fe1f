/* elsa stats: mean expression differences over paired subjects. */
#include "stats/expression.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "interp/combine.h"
#include "mesh/rigid.h"
#include "stats/selection.h"

elsa_stats_expression_options elsa_stats_expression_options_default(void)
{
    elsa_stats_expression_options o;
    o.pair_by = "subject";
    o.key = "expression";
    o.from = NULL;
    o.to = NULL;
    o.n_where = 0;
    o.where = NULL;
    return o;
}

static void free_strings(char **v, int64_t n)
{
    if (!v)
        return;
    for (int64_t i = 0; i < n; i++)
        elsa_free(v[i]);
    elsa_free(v);
}

void elsa_stats_expression_free(elsa_stats_expression **x)
{
    if (!x || !*x)
        return;
    elsa_stats_expression *p = *x;
    free_strings(p->subjects, p->n_pairs);
    free_strings(p->skipped, p->n_skipped);
    free_strings(p->skipped_reason, p->n_skipped);
    elsa_free(p->from_row);
    elsa_free(p->to_row);
    elsa_free(p->delta);
    elsa_free(p->delta_sd);
    elsa_free(p->bending_delta);
    elsa_free(p->from_mean);
    elsa_free(p->from_bending);
    elsa_free(p);
    *x = NULL;
}

typedef struct tagged {
    char subject[ELSA_STORE_STRING_MAX];
    int64_t row;
    int which; /* 0 from, 1 to */
} tagged;

static int tagged_cmp(const void *a, const void *b)
{
    const tagged *x = a, *y = b;
    int c = strcmp(x->subject, y->subject);
    if (c)
        return c;
    if (x->which != y->which)
        return x->which - y->which;
    return x->row < y->row ? -1 : x->row > y->row;
}

static char *dup(elsa_context *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = elsa_malloc(ctx, n, 1);
    if (p)
        memcpy(p, s, n);
    return p;
}

static int check_key(elsa_context *ctx, const elsa_store *s, const char *key)
{
    char path[ELSA_STORE_STRING_MAX + 32];
    snprintf(path, sizeof path, "/shapes/labels/%s", key);
    if (!key[0] || strchr(key, '/') || elsa_store_path_kind(s, path) != 2) {
        /* the selection's message lists the keys */
        char cond[ELSA_STORE_STRING_MAX + 8];
        snprintf(cond, sizeof cond, "%s=x", key[0] ? key : "?");
        const char *w[1] = {cond};
        elsa_stats_selection *sel = NULL;
        int rc = elsa_stats_selection_alloc(ctx, s, 1, w, &sel);
        elsa_stats_selection_free(&sel);
        return rc ? rc : elsa_error(ctx, ELSA_EINPUT, "no label '%s'", key);
    }
    return ELSA_OK;
}

/* The rows with key == value among those meeting opts' where conditions
 * (EINPUT with the values listed when none). */
static int rows_with(elsa_context *ctx, const elsa_store *s,
                     const elsa_stats_expression_options *opts, const char *key,
                     const char *value, elsa_stats_selection **sel)
{
    enum { MAX_WHERE = 63 };
    if (opts->n_where < 0 || opts->n_where > MAX_WHERE || (opts->n_where > 0 && !opts->where))
        return elsa_error(ctx, ELSA_EUSAGE, "expression: at most %d where conditions",
                          MAX_WHERE);
    char cond[2 * ELSA_STORE_STRING_MAX + 2];
    snprintf(cond, sizeof cond, "%s=%s", key, value);
    const char *w[MAX_WHERE + 1] = {cond};
    for (int i = 0; i < opts->n_where; i++)
        w[i + 1] = opts->where[i];
    return elsa_stats_selection_alloc(ctx, s, opts->n_where + 1, w, sel);
}

int elsa_stats_expression_run(elsa_context *ctx, const elsa_store *s,
                              const elsa_stats_expression_options *opts,
                              elsa_stats_expression **out)
{
    if (!opts || !opts->from || !opts->to || !opts->from[0] || !opts->to[0])
        return elsa_error(ctx, ELSA_EUSAGE, "expression: give from and to");
    if (!strcmp(opts->from, opts->to))
        return elsa_error(ctx, ELSA_EUSAGE, "expression: from and to are both '%s'",
                          opts->from);
    if (strchr(opts->from, ',') || strchr(opts->to, ','))
        return elsa_error(ctx, ELSA_EUSAGE, "expression: from and to take one value each");
    const char *pair_by = opts->pair_by ? opts->pair_by : "subject";
    const char *key = opts->key ? opts->key : "expression";
    int rc = check_key(ctx, s, pair_by);
    if (!rc)
        rc = check_key(ctx, s, key);
    if (rc)
        return rc;
    elsa_stats_selection *sf = NULL, *st = NULL;
    rc = rows_with(ctx, s, opts, key, opts->from, &sf);
    if (!rc)
        rc = rows_with(ctx, s, opts, key, opts->to, &st);
    if (rc) {
        elsa_stats_selection_free(&sf);
        return rc;
    }
    const int32_t E = elsa_store_E(s);
    const int64_t nt = sf->n + st->n;
    tagged *tg = elsa_malloc(ctx, (size_t)nt, sizeof *tg);
    elsa_stats_expression *x = elsa_malloc(ctx, 1, sizeof *x);
    rc = tg && x ? ELSA_OK : ELSA_ENOMEM;
    int64_t m = 0;
    for (int which = 0; which < 2 && !rc; which++) {
        const elsa_stats_selection *q = which ? st : sf;
        for (int64_t i = 0; i < q->n && !rc; i++) {
            rc = elsa_store_label_get(ctx, s, pair_by, q->rows[i], tg[m].subject,
                                      sizeof tg[m].subject);
            tg[m].row = q->rows[i];
            tg[m].which = which;
            if (!rc && !tg[m].subject[0])
                x->unlabelled++;
            else if (!rc)
                m++;
        }
    }
    elsa_stats_selection_free(&sf);
    elsa_stats_selection_free(&st);
    if (!rc) {
        qsort(tg, (size_t)m, sizeof *tg, tagged_cmp);
        x->E = E;
        int64_t groups = 0;
        for (int64_t i = 0; i < m; i++)
            groups += i == 0 || strcmp(tg[i].subject, tg[i - 1].subject);
        size_t g = (size_t)(groups ? groups : 1);
        x->subjects = elsa_malloc(ctx, g, sizeof(char *));
        x->from_row = elsa_malloc(ctx, g, sizeof(int64_t));
        x->to_row = elsa_malloc(ctx, g, sizeof(int64_t));
        x->skipped = elsa_malloc(ctx, g, sizeof(char *));
        x->skipped_reason = elsa_malloc(ctx, g, sizeof(char *));
        x->delta = elsa_malloc(ctx, (size_t)E, sizeof(double));
        x->delta_sd = elsa_malloc(ctx, (size_t)E, sizeof(double));
        x->bending_delta = elsa_malloc(ctx, (size_t)E, sizeof(double));
        x->from_mean = elsa_malloc(ctx, (size_t)E, sizeof(double));
        x->from_bending = elsa_malloc(ctx, (size_t)E, sizeof(double));
        rc = x->subjects && x->from_row && x->to_row && x->skipped && x->skipped_reason &&
                     x->delta && x->delta_sd && x->bending_delta && x->from_mean &&
                     x->from_bending
                 ? ELSA_OK
                 : ELSA_ENOMEM;
    }
    double *row = elsa_malloc(ctx, (size_t)E, sizeof *row);
    double *fl = elsa_malloc(ctx, (size_t)E, sizeof *fl);
    double *tl = elsa_malloc(ctx, (size_t)E, sizeof *tl);
    double *fb = elsa_malloc(ctx, (size_t)E, sizeof *fb);
    double *tb = elsa_malloc(ctx, (size_t)E, sizeof *tb);
    double *ref = elsa_malloc(ctx, (size_t)E, sizeof *ref);
    double *sq = elsa_malloc(ctx, (size_t)E, sizeof *sq);
    if (!rc && !(row && fl && tl && fb && tb && ref && sq))
        rc = ELSA_ENOMEM;
    for (int64_t i = 0; i < m && !rc;) {
        int64_t j = i, nf = 0, nto = 0;
        while (j < m && !strcmp(tg[j].subject, tg[i].subject)) {
            nf += tg[j].which == 0;
            nto += tg[j].which == 1;
            j++;
        }
        if (!nf || !nto) {
            char reason[ELSA_STORE_STRING_MAX + 32];
            snprintf(reason, sizeof reason, "no '%s' row", nf ? opts->to : opts->from);
            x->skipped[x->n_skipped] = dup(ctx, tg[i].subject);
            x->skipped_reason[x->n_skipped] = dup(ctx, reason);
            if (!x->skipped[x->n_skipped] || !x->skipped_reason[x->n_skipped])
                rc = ELSA_ENOMEM;
            x->n_skipped++;
            i = j;
            continue;
        }
        memset(fl, 0, sizeof(double) * (size_t)E);
        memset(tl, 0, sizeof(double) * (size_t)E);
        for (int64_t q = i; q < j && !rc; q++) {
            rc = elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, tg[q].row, row);
            double *acc = tg[q].which ? tl : fl;
            double f = 1.0 / (double)(tg[q].which ? nto : nf);
            for (int32_t e = 0; e < E && !rc; e++)
                acc[e] += f * row[e];
        }
        /* group order: from rows first, then to rows (sorted by which) */
        const int64_t frow = tg[i].row, trow = tg[i + nf].row;
        if (!rc)
            rc = elsa_store_row(ctx, s, ELSA_STORE_BENDING, frow, fb);
        if (!rc)
            rc = elsa_store_row(ctx, s, ELSA_STORE_BENDING, trow, tb);
        if (rc)
            break;
        const int64_t p = x->n_pairs;
        if (p == 0)
            memcpy(ref, fb, sizeof(double) * (size_t)E);
        for (int32_t e = 0; e < E; e++) {
            double dl = tl[e] - fl[e];
            x->delta[e] += dl;
            sq[e] += dl * dl;
            x->from_mean[e] += fl[e];
            x->bending_delta[e] += elsa_interp_unwrap(tb[e] - fb[e], 0.0);
            x->from_bending[e] += elsa_interp_unwrap(fb[e], ref[e]);
        }
        x->subjects[p] = dup(ctx, tg[i].subject);
        if (!x->subjects[p])
            rc = ELSA_ENOMEM;
        x->from_row[p] = frow;
        x->to_row[p] = trow;
        x->multiple += nf > 1 || nto > 1;
        x->n_pairs++;
        i = j;
    }
    if (!rc && x->n_pairs == 0) {
        char list[600];
        size_t used = 0;
        list[0] = '\0';
        for (int64_t i = 0; i < x->n_skipped && used + 8 < sizeof list; i++) {
            int w = snprintf(list + used, sizeof list - used, "%s%s (%s)", i ? ", " : "",
                             x->skipped[i], x->skipped_reason[i]);
            if (w < 0 || (size_t)w >= sizeof list - used)
                break;
            used += (size_t)w;
        }
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: no %s has both %s = %s and %s = %s%s%s",
                        elsa_store_path(s), pair_by, key, opts->from, key, opts->to,
                        x->n_skipped ? "; skipped: " : "", list);
    }
    if (!rc) {
        const double np = (double)x->n_pairs;
        for (int32_t e = 0; e < E; e++) {
            x->delta[e] /= np;
            double v = x->n_pairs > 1 ? (sq[e] - np * x->delta[e] * x->delta[e]) / (np - 1) : 0;
            x->delta_sd[e] = sqrt(v > 0 ? v : 0);
            x->from_mean[e] /= np;
            x->bending_delta[e] /= np;
            x->from_bending[e] = elsa_interp_unwrap(x->from_bending[e] / np, 0.0);
        }
    }
    elsa_free(tg);
    elsa_free(row);
    elsa_free(fl);
    elsa_free(tl);
    elsa_free(fb);
    elsa_free(tb);
    elsa_free(ref);
    elsa_free(sq);
    if (rc) {
        elsa_stats_expression_free(&x);
        return rc;
    }
    *out = x;
    return ELSA_OK;
}

int elsa_stats_expression_subject(elsa_context *ctx, const elsa_store *s,
                                  const elsa_stats_expression_options *opts,
                                  const char *subject, double *L, double *beta, int64_t *row)
{
    const char *pair_by = opts->pair_by ? opts->pair_by : "subject";
    const char *key = opts->key ? opts->key : "expression";
    char c1[2 * ELSA_STORE_STRING_MAX + 2], c2[2 * ELSA_STORE_STRING_MAX + 2];
    snprintf(c1, sizeof c1, "%s=%s", pair_by, subject);
    snprintf(c2, sizeof c2, "%s=%s", key, opts->from);
    const char *w[2] = {c1, c2};
    elsa_stats_selection *sel = NULL;
    int rc = elsa_stats_selection_alloc(ctx, s, 2, w, &sel);
    if (rc)
        return rc;
    const int32_t E = elsa_store_E(s);
    double *r = elsa_malloc(ctx, (size_t)E, sizeof *r);
    rc = r ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        memset(L, 0, sizeof(double) * (size_t)E);
    for (int64_t i = 0; i < sel->n && !rc; i++) {
        rc = elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, sel->rows[i], r);
        for (int32_t e = 0; e < E && !rc; e++)
            L[e] += r[e] / (double)sel->n;
    }
    if (!rc && beta)
        rc = elsa_store_row(ctx, s, ELSA_STORE_BENDING, sel->rows[0], beta);
    if (!rc && row)
        *row = sel->rows[0];
    elsa_free(r);
    elsa_stats_selection_free(&sel);
    return rc;
}

/* acc += R (T - F), all V x 3. */
static void add_rotated_difference(int32_t V, const double *R, const double *T, const double *F,
                                   double *acc)
{
    for (int32_t v = 0; v < V; v++) {
        double d[3] = {T[3 * v] - F[3 * v], T[3 * v + 1] - F[3 * v + 1],
                       T[3 * v + 2] - F[3 * v + 2]};
        for (int i = 0; i < 3; i++)
            acc[3 * v + i] += R[3 * i] * d[0] + R[3 * i + 1] * d[1] + R[3 * i + 2] * d[2];
    }
}

int elsa_stats_expression_reference(elsa_context *ctx, const elsa_store *s,
                                    const elsa_stats_expression *x, int64_t base_row,
                                    double factor, double *X)
{
    const int32_t V = elsa_store_V(s);
    const size_t n3 = 3 * (size_t)V;
    double *F = elsa_malloc(ctx, n3, sizeof(double)), *T = elsa_malloc(ctx, n3, sizeof(double));
    double *D = elsa_malloc(ctx, n3, sizeof(double)), *B0 = elsa_malloc(ctx, n3, sizeof(double));
    int rc = F && T && D && B0 ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        rc = elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, base_row >= 0 ? base_row : x->from_row[0],
                            B0);
    if (!rc) {
        memset(X, 0, n3 * sizeof(double));
        memset(D, 0, n3 * sizeof(double));
    }
    for (int64_t i = 0; i < x->n_pairs && !rc; i++) {
        double R[9], t[3];
        rc = elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, x->from_row[i], F);
        if (!rc)
            rc = elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, x->to_row[i], T);
        if (!rc)
            rc = elsa_rigid_fit(ctx, V, F, B0, NULL, R, t);
        if (rc)
            break;
        add_rotated_difference(V, R, T, F, D);
        if (base_row < 0) { /* the mean base: the aligned from rows */
            elsa_rigid_apply(V, F, R, t);
            for (size_t k = 0; k < n3; k++)
                X[k] += F[k] / (double)x->n_pairs;
        }
    }
    for (size_t k = 0; !rc && k < n3; k++)
        X[k] = (base_row >= 0 ? B0[k] : X[k]) + factor * D[k] / (double)x->n_pairs;
    elsa_free(F);
    elsa_free(T);
    elsa_free(D);
    elsa_free(B0);
    return rc;
}

void elsa_stats_expression_realise(const elsa_stats_expression *x, const double *base,
                                   double factor, double *L, double *beta)
{
    for (int32_t e = 0; e < x->E; e++) {
        L[e] = base[e] + factor * x->delta[e];
        if (!isnan(beta[e]))
            beta[e] = elsa_interp_unwrap(beta[e] + factor * x->bending_delta[e], 0.0);
    }
}

void elsa_stats_expression_name(const elsa_stats_expression_options *opts, char *buf,
                                size_t size)
{
    if (!size)
        return;
    snprintf(buf, size, "expr-%s-%s", opts->from, opts->to);
    for (int i = 0; i < opts->n_where; i++)
        snprintf(buf + strlen(buf), size - strlen(buf), "%s%s", i ? ";" : "-", opts->where[i]);
    for (char *q = buf; *q; q++)
        if (*q == '/')
            *q = '_';
}
