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
        } else {
            char k2[4 * ELSA_STORE_STRING_MAX], *v2 = malloc(4 * 65536);
            if (!v2) {
                free(value);
                return -1;
            }
            printf("%s%s: %s\n", indent, cli_escape(key, k2, sizeof k2),
                   cli_escape(value, v2, 4 * 65536));
            free(v2);
        }
        free(value);
    }
    if (json)
        printf("}");
    return 0;
}

/* Reads every row of every matrix (HDF5 verifies each chunk's checksum,
 * elsa each value) and every result dataset; *rows counts the rows read. */
static int verify(elsa_context *ctx, const elsa_store *s, int64_t *rows, int64_t *results)
{
    const int64_t N = elsa_store_N(s);
    const elsa_store_matrix m[3] = {ELSA_STORE_LENGTHS, ELSA_STORE_BENDING,
                                    ELSA_STORE_POSITIONS};
    double *buf = malloc(sizeof(double) * (size_t)elsa_store_row_width(s, ELSA_STORE_POSITIONS)
                         + sizeof(double) * (size_t)elsa_store_E(s));
    if (!buf)
        return elsa_error(ctx, ELSA_ENOMEM, "out of memory");
    int rc = ELSA_OK;
    *rows = *results = 0;
    for (int k = 0; k < 3 && !rc; k++)
        for (int64_t r = 0; r < N && !rc; r++)
            rc = elsa_store_row(ctx, s, m[k], r, buf);
    if (!rc)
        *rows = N;
    for (int64_t r = 0; r < N && !rc; r++) {
        char src[ELSA_STORE_SOURCE_MAX];
        rc = elsa_store_row_source(ctx, s, r, src, sizeof src);
    }
    int64_t nr = 0;
    if (!rc)
        rc = elsa_store_child_count(ctx, s, "/results", &nr);
    for (int64_t i = 0; i < nr && !rc; i++) {
        char name[ELSA_STORE_STRING_MAX], group[ELSA_STORE_STRING_MAX + 16];
        int64_t nd = 0;
        rc = elsa_store_child_name(ctx, s, "/results", i, name, sizeof name);
        snprintf(group, sizeof group, "/results/%s", name);
        if (!rc)
            rc = elsa_store_child_count(ctx, s, group, &nd);
        for (int64_t d = 0; d < nd && !rc; d++) {
            char ds[ELSA_STORE_STRING_MAX];
            int rank = 0;
            int64_t dims[ELSA_STORE_MAX_RANK];
            rc = elsa_store_child_name(ctx, s, group, d, ds, sizeof ds);
            if (!rc)
                rc = elsa_store_result_dims(ctx, s, name, ds, &rank, dims);
            int64_t width = 1;
            for (int j = 1; !rc && j < rank; j++)
                width *= dims[j];
            double *row = rc ? NULL : malloc(sizeof(double) * (size_t)(width > 0 ? width : 1));
            if (!rc && !row)
                rc = elsa_error(ctx, ELSA_ENOMEM, "out of memory");
            for (int64_t r = 0; !rc && r < dims[0]; r++)
                rc = elsa_store_result_read_rows(ctx, s, name, ds, r, 1, row);
            free(row);
            if (!rc)
                ++*results;
        }
    }
    free(buf);
    return rc;
}

static int describe(elsa_context *ctx, const char *path, int json, int first, int check)
{
    elsa_store *s = NULL;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s))
        return -1;
    int64_t verified_rows = 0, verified_results = 0;
    if (check && verify(ctx, s, &verified_rows, &verified_results)) {
        elsa_store_close(&s);
        return -1;
    }
    int64_t stale_bytes = 0;
    char stale_first[1024];
    int64_t stale = elsa_store_stale_temporaries(path, &stale_bytes, stale_first,
                                                 sizeof stale_first);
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
        if (check)
            printf("      \"verified\": {\"rows\": %lld, \"results\": %lld},\n",
                   (long long)verified_rows, (long long)verified_results);
        printf("      \"stale_temporaries\": %lld, \"stale_bytes\": %lld,\n",
               (long long)stale, (long long)stale_bytes);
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
        if (check)
            printf("  verified: every row (%lld x lengths, bending, positions, sources) and "
                   "%lld result datasets read, checksums and values good\n",
                   (long long)verified_rows, (long long)verified_results);
        if (stale) {
            char e[4200];
            printf("  note: %lld temporary file%s of killed elsa processes beside it (%s%s, "
                   "%.3g MB); the next write of the store removes %s\n", (long long)stale,
                   stale == 1 ? "" : "s", cli_escape(stale_first, e, sizeof e),
                   stale > 1 ? ", ..." : "", (double)stale_bytes / 1e6,
                   stale == 1 ? "it" : "them");
        }
        if (N > 0) {
            char a[ELSA_STORE_STRING_MAX], b[ELSA_STORE_STRING_MAX];
            char ea[4 * ELSA_STORE_STRING_MAX], eb[4 * ELSA_STORE_STRING_MAX];
            if (elsa_store_row_name(ctx, s, 0, a, sizeof a) ||
                elsa_store_row_name(ctx, s, N - 1, b, sizeof b)) {
                elsa_store_close(&s);
                return -1;
            }
            printf("  rows: %s%s%s\n", cli_escape(a, ea, sizeof ea),
                   N > 2 ? " ... " : N == 2 ? ", " : "", N > 1 ? cli_escape(b, eb, sizeof eb) : "");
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
            char e[4 * ELSA_STORE_STRING_MAX];
            printf("    %s (%d value%s):", cli_escape(key, e, sizeof e), v->n,
                   v->n == 1 ? "" : "s");
            for (int32_t i = 0; i < v->n; i++)
                printf("%s %s %lld", i ? "," : "",
                       v->value[i][0] ? cli_escape(v->value[i], e, sizeof e) : "(unset)",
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

int cli_info_store(int n, char **paths, int json, int check)
{
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("info", CLI_IO, "out of memory");
    int code = CLI_OK, shown = 0;
    if (json)
        printf("{\n  \"stores\": [\n");
    for (int i = 0; i < n; i++) {
        elsa_context_clear(ctx);
        if (describe(ctx, paths[i], json, shown == 0, check)) {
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
