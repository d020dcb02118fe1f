/* elsa info on a shape-space store: sizes, labels with value counts,
 * results, provenance.  Called from cmd_info.c. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* Prints the attributes of path as "key: value" lines (text) or a JSON
 * object. */
static int print_attrs(elsa_context *ctx, const elsa_store *s, const char *path, int json,
                       const char *indent)
{
    int64_t n = 0;
    if (elsa_store_attr_count(ctx, s, path, &n))
        return -1;
    if (json)
        printf("{");
    for (int64_t i = 0; i < n; i++) {
        char key[ELSA_STORE_STRING_MAX], *value = malloc(65536);
        if (!value)
            return -1;
        if (elsa_store_attr_name(ctx, s, path, i, key, sizeof key) ||
            elsa_store_attr_get(ctx, s, path, key, value, 65536)) {
            free(value);
            return -1;
        }
        if (json) {
            printf("%s", i ? ", " : "");
            cli_json_string(stdout, key);
            printf(": ");
            cli_json_string(stdout, value);
        } else
            printf("%s%s: %s\n", indent, key, value);
        free(value);
    }
    if (json)
        printf("}");
    return 0;
}

static int describe(elsa_context *ctx, const char *path, int json, int first)
{
    elsa_store *s = NULL;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s))
        return -1;
    const elsa_topology *t = elsa_store_topology(s);
    int64_t N = elsa_store_N(s);
    int rc = 0;
    if (json) {
        printf("%s    {\"store\": ", first ? "" : ",\n");
        cli_json_string(stdout, path);
        printf(", \"format_version\": %d, \"N\": %lld, \"V\": %d, \"E\": %d, \"F\": %d, "
               "\"boundary_edges\": %d, \"boundary_loops\": %d, \"components\": %d, \"genus\": %d,"
               "\n",
               elsa_store_format_version(s), (long long)N, t->V, t->E, t->F, t->n_boundary_edges,
               t->n_boundary_loops, t->n_components, t->genus);
        const elsa_manifold *r = elsa_store_source(s);
        if (r)
            printf("      \"repair\": {\"source_V\": %d, \"source_F\": %d, \"duplicated_faces\": "
                   "%d, \"dropped_faces\": %d, \"removed_vertices\": %d, \"pinched_vertices\": "
                   "%d, \"added_vertices\": %d},\n",
                   r->source_V, r->source_F, r->duplicated, r->dropped, r->removed, r->pinched,
                   r->added);
        printf("      \"labels\": {");
    } else {
        printf("%s: elsa shape-space store, format version %d\n", path,
               elsa_store_format_version(s));
        printf("  N %lld shape%s  V %d  E %d  F %d  boundary edges %d  loops %d  components %d  "
               "genus %d\n",
               (long long)N, N == 1 ? "" : "s", t->V, t->E, t->F, t->n_boundary_edges, t->n_boundary_loops,
               t->n_components, t->genus);
        if (elsa_store_source(s)) {
            char what[256];
            cli_describe_repair(elsa_store_source(s), what, sizeof what);
            printf("  repaired on import (/topology/source): %s\n", what);
        }
        if (N > 0) {
            char a[ELSA_STORE_STRING_MAX], b[ELSA_STORE_STRING_MAX];
            if (!elsa_store_row_name(ctx, s, 0, a, sizeof a) &&
                !elsa_store_row_name(ctx, s, N - 1, b, sizeof b))
                printf("  rows: %s%s%s\n", a, N > 2 ? " ... " : N == 2 ? ", " : "",
                       N > 1 ? b : "");
        }
    }
    int64_t nk = 0;
    rc = elsa_store_child_count(ctx, s, "/shapes/labels", &nk) ? -1 : 0;
    if (!json && !rc)
        printf("  labels:%s\n", nk ? "" : " none");
    for (int64_t k = 0; k < nk && !rc; k++) {
        char key[ELSA_STORE_STRING_MAX];
        elsa_store_label_values *v = NULL;
        if (elsa_store_child_name(ctx, s, "/shapes/labels", k, key, sizeof key) ||
            elsa_store_label_values_alloc(ctx, s, key, &v)) {
            rc = -1;
            break;
        }
        if (json) {
            printf("%s", k ? ", " : "");
            cli_json_string(stdout, key);
            printf(": {");
            for (int32_t i = 0; i < v->n; i++) {
                printf("%s", i ? ", " : "");
                cli_json_string(stdout, v->value[i]);
                printf(": %lld", (long long)v->count[i]);
            }
            printf("}");
        } else {
            printf("    %s (%d value%s):", key, v->n, v->n == 1 ? "" : "s");
            for (int32_t i = 0; i < v->n; i++)
                printf("%s %s %lld", i ? "," : "", v->value[i][0] ? v->value[i] : "(unset)",
                       (long long)v->count[i]);
            printf("\n");
        }
        elsa_store_label_values_free(&v);
    }
    /* results */
    int64_t nr = 0;
    if (!rc && elsa_store_child_count(ctx, s, "/results", &nr))
        rc = -1;
    if (json && !rc)
        printf("},\n      \"results\": {");
    else if (!rc)
        printf("  results:%s\n", nr ? "" : " none");
    for (int64_t r = 0; r < nr && !rc; r++) {
        char name[ELSA_STORE_STRING_MAX], group[ELSA_STORE_STRING_MAX + 16];
        int64_t nd = 0;
        if (elsa_store_child_name(ctx, s, "/results", r, name, sizeof name)) {
            rc = -1;
            break;
        }
        snprintf(group, sizeof group, "/results/%s", name);
        if (elsa_store_child_count(ctx, s, group, &nd)) {
            rc = -1;
            break;
        }
        if (json) {
            printf("%s", r ? ", " : "");
            cli_json_string(stdout, name);
            printf(": {\"datasets\": {");
        } else
            printf("    %s:", name);
        for (int64_t d = 0; d < nd && !rc; d++) {
            char ds[ELSA_STORE_STRING_MAX];
            int rank = 0;
            int64_t dims[ELSA_STORE_MAX_RANK];
            if (elsa_store_child_name(ctx, s, group, d, ds, sizeof ds)) {
                rc = -1;
                break;
            }
            int ok = elsa_store_result_dims(ctx, s, name, ds, &rank, dims) == ELSA_OK;
            elsa_context_clear(ctx);
            if (json) {
                printf("%s", d ? ", " : "");
                cli_json_string(stdout, ds);
                printf(": [");
                for (int i = 0; ok && i < rank; i++)
                    printf("%s%lld", i ? ", " : "", (long long)dims[i]);
                printf("]");
            } else {
                printf("%s %s", d ? "," : "", ds);
                if (ok) {
                    printf(" [");
                    for (int i = 0; i < rank; i++)
                        printf("%s%lld", i ? "," : "", (long long)dims[i]);
                    printf("]");
                }
            }
        }
        if (json) {
            printf("}, \"attrs\": ");
            if (print_attrs(ctx, s, group, 1, ""))
                rc = -1;
            printf("}");
        } else {
            printf("\n");
            if (print_attrs(ctx, s, group, 0, "      "))
                rc = -1;
        }
    }
    /* provenance: the creating write, then each update */
    if (json && !rc)
        printf("},\n      \"provenance\": [");
    else if (!rc)
        printf("  provenance:\n");
    if (!rc && elsa_store_path_kind(s, "/provenance") == 1) {
        if (json)
            printf("\n        ");
        else
            printf("    created:\n");
        if (print_attrs(ctx, s, "/provenance", json, "      "))
            rc = -1;
        int64_t np = 0;
        if (!rc && elsa_store_child_count(ctx, s, "/provenance", &np))
            rc = -1;
        for (int64_t i = 0; i < np && !rc; i++) {
            char name[ELSA_STORE_STRING_MAX], group[ELSA_STORE_STRING_MAX + 16];
            if (elsa_store_child_name(ctx, s, "/provenance", i, name, sizeof name)) {
                rc = -1;
                break;
            }
            snprintf(group, sizeof group, "/provenance/%s", name);
            if (elsa_store_path_kind(s, group) != 1)
                continue;
            if (json)
                printf(",\n        ");
            else
                printf("    %s:\n", name);
            if (print_attrs(ctx, s, group, json, "      "))
                rc = -1;
        }
    }
    if (json && !rc)
        printf("]}");
    elsa_store_close(&s);
    return rc;
}

int cli_info_store(int n, char **paths, int json)
{
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("info", CLI_IO, "out of memory");
    int code = CLI_OK, shown = 0;
    if (json)
        printf("{\n  \"stores\": [\n");
    for (int i = 0; i < n; i++) {
        elsa_context_clear(ctx);
        if (describe(ctx, paths[i], json, shown == 0)) {
            fflush(stdout);
            int e = cli_fail("info", ctx);
            if (e > code)
                code = e;
        } else
            shown++;
    }
    if (json)
        printf("\n  ]\n}\n");
    elsa_context_free(&ctx);
    return code;
}
