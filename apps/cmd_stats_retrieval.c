/* --by LABEL of elsa dist and elsa compare: how well each distance
 * retrieves rows of the same label (stats/retrieval.h), in text, JSON and
 * CSV. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_stats.h"

int sc_by_option(const char *cmd, int c, const char *arg, sc_by *b)
{
    switch (c) {
    case SC_OPT_BY:
        if (b->n == SC_MAX_BY)
            return cli_usage_error(cmd, "at most %d --by labels", SC_MAX_BY);
        if (!*arg || strchr(arg, '/') || strchr(arg, '='))
            return cli_usage_error(cmd, "--by '%s': need a label name (e.g. --by subject)", arg);
        for (int i = 0; i < b->n; i++)
            if (!strcmp(b->key[i], arg))
                return cli_usage_error(cmd, "--by %s given twice", arg);
        b->key[b->n++] = arg;
        return CLI_OK;
    case SC_OPT_BY_OUTPUT:
        b->output = arg;
        return CLI_OK;
    default:
        return -1;
    }
}

int sc_by_check(const char *cmd, const sc_by *b)
{
    if (b->output && !b->n)
        return cli_usage_error(cmd, "--by-output needs --by LABEL");
    return CLI_OK;
}

void sc_retrieval_free(sc_retrieval *r)
{
    for (int k = 0; k < SC_MAX_BY; k++) {
        free(r->group[k]);
        r->group[k] = NULL;
    }
    free(r->scores);
    r->scores = NULL;
}

int sc_retrieval_labels(const char *cmd, elsa_context *ctx, const elsa_store *s,
                        const elsa_stats_selection *sel, const sc_by *by, sc_retrieval *r)
{
    memset(r, 0, sizeof *r);
    r->n_by = by->n;
    r->n = sel->n;
    int32_t *count = NULL;
    for (int k = 0; k < by->n; k++) {
        r->key[k] = by->key[k];
        r->group[k] = malloc(sizeof(int32_t) * (size_t)sel->n);
        if (!r->group[k])
            return cli_error(cmd, CLI_IO, "out of memory");
        int32_t nv = 0;
        if (elsa_stats_selection_groups(ctx, s, sel, by->key[k], r->group[k], &nv))
            return cli_fail(cmd, ctx);
        count = calloc((size_t)nv + 1, sizeof *count);
        if (!count)
            return cli_error(cmd, CLI_IO, "out of memory");
        int shared = 0;
        for (int64_t i = 0; i < sel->n; i++)
            if (r->group[k][i] >= 0)
                shared |= ++count[r->group[k][i]] == 2;
        free(count);
        if (!shared)
            return cli_error(cmd, CLI_INPUT, "%s: label '%s': no value is shared by two of the "
                             "%lld selected rows (nothing to retrieve)", elsa_store_path(s),
                             by->key[k], (long long)sel->n);
    }
    return CLI_OK;
}

int sc_retrieval_score(const char *cmd, elsa_context *ctx, sc_retrieval *r, int n_dist,
                       const double *const *D, const char *const *ids,
                       const char *const *names)
{
    if (n_dist > SC_MAX_DIST)
        return cli_error(cmd, CLI_USAGE, "at most %d distances", SC_MAX_DIST);
    r->n_dist = n_dist;
    r->scores = calloc((size_t)(r->n_by * n_dist + 1), sizeof *r->scores);
    if (!r->scores)
        return cli_error(cmd, CLI_IO, "out of memory");
    for (int d = 0; d < n_dist; d++) {
        r->id[d] = ids[d];
        r->name[d] = names[d];
    }
    for (int k = 0; k < r->n_by; k++)
        for (int d = 0; d < n_dist; d++)
            if (elsa_stats_retrieval(ctx, r->n, D[d], r->group[k], &r->scores[k * n_dist + d]))
                return cli_fail(cmd, ctx);
    return CLI_OK;
}

void sc_retrieval_print(FILE *f, const sc_retrieval *r)
{
    int w = 8;
    for (int d = 0; d < r->n_dist; d++)
        w = (int)strlen(r->name[d]) > w ? (int)strlen(r->name[d]) : w;
    for (int k = 0; k < r->n_by; k++) {
        const elsa_stats_retrieval_scores *s0 = &r->scores[k * r->n_dist];
        fprintf(f, "  retrieval by %s: %lld value%s, %lld quer%s", r->key[k],
                (long long)s0->groups, s0->groups == 1 ? "" : "s", (long long)s0->queries,
                s0->queries == 1 ? "y" : "ies");
        if (s0->singletons)
            fprintf(f, " (%lld row%s alone in %s value)", (long long)s0->singletons,
                    s0->singletons == 1 ? "" : "s", s0->singletons == 1 ? "its" : "their");
        if (s0->rows < r->n)
            fprintf(f, ", %lld unlabelled row%s left out", (long long)(r->n - s0->rows),
                    r->n - s0->rows == 1 ? "" : "s");
        fprintf(f, "; chance %.1f%%\n", 100 * s0->chance);
        fprintf(f, "    %-*s  nearest same    mAP  between/within\n", w, "distance");
        for (int d = 0; d < r->n_dist; d++) {
            const elsa_stats_retrieval_scores *s = &r->scores[k * r->n_dist + d];
            fprintf(f, "    %-*s  %11.1f%%  %5.3f  %.4g\n", w, r->name[d], 100 * s->nn_rate,
                    s->map, s->ratio);
        }
    }
}

/* A number as JSON: NaN and infinities as null. */
static void json_number(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.9g", v);
    else
        fputs("null", f);
}

void sc_retrieval_json(FILE *f, const sc_retrieval *r)
{
    fputs("[", f);
    for (int k = 0; k < r->n_by; k++) {
        const elsa_stats_retrieval_scores *s0 = &r->scores[k * r->n_dist];
        fprintf(f, "%s{\"by\": ", k ? ", " : "");
        cli_json_string(f, r->key[k]);
        fprintf(f, ", \"values\": %lld, \"rows\": %lld, \"queries\": %lld, \"singletons\": %lld, "
                "\"chance\": ", (long long)s0->groups, (long long)s0->rows,
                (long long)s0->queries, (long long)s0->singletons);
        json_number(f, s0->chance);
        fputs(", \"distances\": [", f);
        for (int d = 0; d < r->n_dist; d++) {
            const elsa_stats_retrieval_scores *s = &r->scores[k * r->n_dist + d];
            fprintf(f, "%s{\"distance\": ", d ? ", " : "");
            cli_json_string(f, r->id[d]);
            fputs(", \"name\": ", f);
            cli_json_string(f, r->name[d]);
            fputs(", \"nn_same\": ", f);
            json_number(f, s->nn_rate);
            fputs(", \"map\": ", f);
            json_number(f, s->map);
            fputs(", \"within\": ", f);
            json_number(f, s->within);
            fputs(", \"between\": ", f);
            json_number(f, s->between);
            fputs(", \"ratio\": ", f);
            json_number(f, s->ratio);
            fputs("}", f);
        }
        fputs("]}", f);
    }
    fputs("]", f);
}

int sc_retrieval_csv(elsa_context *ctx, const char *path, const sc_retrieval *r)
{
    cli_out o = {0};
    int rc = cli_out_open(ctx, path, &o);
    if (rc)
        return rc;
    fputs("name,by,distance,nn_same,map,chance,within,between,ratio,queries\n", o.f);
    for (int k = 0; k < r->n_by; k++)
        for (int d = 0; d < r->n_dist; d++) {
            const elsa_stats_retrieval_scores *s = &r->scores[k * r->n_dist + d];
            char name[2 * ELSA_STORE_STRING_MAX];
            snprintf(name, sizeof name, "%s: %s", r->key[k], r->id[d]);
            cli_csv_field(o.f, name);
            fputc(',', o.f);
            cli_csv_field(o.f, r->key[k]);
            fputc(',', o.f);
            cli_csv_field(o.f, r->id[d]);
            const double v[6] = {s->nn_rate, s->map, s->chance, s->within, s->between, s->ratio};
            for (int j = 0; j < 6; j++) {
                if (isnan(v[j]))
                    fputs(",NaN", o.f);
                else
                    fprintf(o.f, ",%.9g", v[j]);
            }
            fprintf(o.f, ",%lld\n", (long long)s->queries);
        }
    rc = cli_out_commit(ctx, &o);
    cli_out_abort(&o);
    return rc;
}
