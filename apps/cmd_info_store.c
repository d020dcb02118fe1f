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

/* What describe reports beside the store's contents. */
typedef struct store_facts {
    int check;                               /* --verify */
    int64_t verified_rows, verified_results; /* what verify read */
    int64_t stale, stale_bytes;              /* temporary files of killed processes */
    char stale_first[1024];                  /* the first of them */
} store_facts;

/* The opening of a store's JSON object, up to its labels. */
static void header_json(const elsa_store *s, const char *path, int first, const store_facts *f)
{
    const elsa_topology *t = elsa_store_topology(s);
    printf("%s    {\"store\": ", first ? "" : ",\n");
    cli_json_string(stdout, path);
    printf(", \"format_version\": %d, \"N\": %lld, \"V\": %d, \"E\": %d, \"F\": %d, "
           "\"boundary_edges\": %d, \"boundary_loops\": %d, \"components\": %d, \"genus\": %d,"
           "\n",
           elsa_store_format_version(s), (long long)elsa_store_N(s), t->V, t->E, t->F,
           t->n_boundary_edges, t->n_boundary_loops, t->n_components, t->genus);
    const elsa_manifold *r = elsa_store_source(s);
    if (r)
        printf("      \"repair\": {\"source_V\": %d, \"source_F\": %d, \"duplicated_faces\": "
               "%d, \"dropped_faces\": %d, \"removed_vertices\": %d, \"pinched_vertices\": "
               "%d, \"added_vertices\": %d},\n",
               r->source_V, r->source_F, r->duplicated, r->dropped, r->removed, r->pinched,
               r->added);
    if (f->check)
        printf("      \"verified\": {\"rows\": %lld, \"results\": %lld},\n",
               (long long)f->verified_rows, (long long)f->verified_results);
    printf("      \"stale_temporaries\": %lld, \"stale_bytes\": %lld,\n", (long long)f->stale,
           (long long)f->stale_bytes);
}

/* The first and last row names ("rows: a ... b"). */
static int print_row_range(elsa_context *ctx, const elsa_store *s)
{
    const int64_t N = elsa_store_N(s);
    if (N < 1)
        return 0;
    char a[ELSA_STORE_STRING_MAX], b[ELSA_STORE_STRING_MAX];
    char ea[4 * ELSA_STORE_STRING_MAX], eb[4 * ELSA_STORE_STRING_MAX];
    if (elsa_store_row_name(ctx, s, 0, a, sizeof a) ||
        elsa_store_row_name(ctx, s, N - 1, b, sizeof b))
        return -1;
    printf("  rows: %s%s%s\n", cli_escape(a, ea, sizeof ea),
           N > 2 ? " ... " : N == 2 ? ", " : "", N > 1 ? cli_escape(b, eb, sizeof eb) : "");
    return 0;
}

/* The text lines of a store up to its labels. */
static int header_text(elsa_context *ctx, const elsa_store *s, const char *path,
                       const store_facts *f)
{
    const elsa_topology *t = elsa_store_topology(s);
    const int64_t N = elsa_store_N(s);
    printf("%s: elsa shape-space store, format version %d\n", path, elsa_store_format_version(s));
    printf("  N %lld shape%s  V %d  E %d  F %d  boundary edges %d  loops %d  components %d  "
           "genus %d\n",
           (long long)N, N == 1 ? "" : "s", t->V, t->E, t->F, t->n_boundary_edges,
           t->n_boundary_loops, t->n_components, t->genus);
    if (elsa_store_source(s)) {
        char what[256];
        cli_describe_repair(elsa_store_source(s), what, sizeof what);
        printf("  repaired on import (/topology/source): %s\n", what);
    }
    if (f->check)
        printf("  verified: every row (%lld x lengths, bending, positions, sources) and "
               "%lld result datasets read, checksums and values good\n",
               (long long)f->verified_rows, (long long)f->verified_results);
    if (f->stale) {
        char e[4200];
        printf("  note: %lld temporary file%s of killed elsa processes beside it (%s%s, "
               "%.3g MB); the next write of the store removes %s\n", (long long)f->stale,
               f->stale == 1 ? "" : "s", cli_escape(f->stale_first, e, sizeof e),
               f->stale > 1 ? ", ..." : "", (double)f->stale_bytes / 1e6,
               f->stale == 1 ? "it" : "them");
    }
    return print_row_range(ctx, s);
}

/* Each label with the count of each of its values. */
static int describe_labels(elsa_context *ctx, const elsa_store *s, int json)
{
    int64_t nk = 0;
    if (json)
        printf("      \"labels\": {");
    if (elsa_store_child_count(ctx, s, "/shapes/labels", &nk))
        return -1;
    if (!json)
        printf("  labels:%s\n", nk ? "" : " none");
    for (int64_t k = 0; k < nk; k++) {
        char key[ELSA_STORE_STRING_MAX];
        elsa_store_label_values *v = NULL;
        if (elsa_store_child_name(ctx, s, "/shapes/labels", k, key, sizeof key) ||
            elsa_store_label_values_alloc(ctx, s, key, &v))
            return -1;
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
    return 0;
}

/* Dataset d of result name (group /results/name) with its dimensions (none
 * shown when they cannot be read). */
static int describe_dataset(elsa_context *ctx, const elsa_store *s, const char *name,
                            const char *group, int64_t d, int json)
{
    char ds[ELSA_STORE_STRING_MAX];
    int rank = 0;
    int64_t dims[ELSA_STORE_MAX_RANK];
    if (elsa_store_child_name(ctx, s, group, d, ds, sizeof ds))
        return -1;
    const int ok = elsa_store_result_dims(ctx, s, name, ds, &rank, dims) == ELSA_OK;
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
    return 0;
}

/* Result r: its datasets, then its attributes (shown even after a dataset
 * could not be named). */
static int describe_result(elsa_context *ctx, const elsa_store *s, int64_t r, int json)
{
    char name[ELSA_STORE_STRING_MAX], group[ELSA_STORE_STRING_MAX + 16];
    int64_t nd = 0;
    if (elsa_store_child_name(ctx, s, "/results", r, name, sizeof name))
        return -1;
    snprintf(group, sizeof group, "/results/%s", name);
    if (elsa_store_child_count(ctx, s, group, &nd))
        return -1;
    if (json) {
        printf("%s", r ? ", " : "");
        cli_json_string(stdout, name);
        printf(": {\"datasets\": {");
    } else
        printf("    %s:", name);
    int rc = 0;
    for (int64_t d = 0; d < nd && !rc; d++)
        rc = describe_dataset(ctx, s, name, group, d, json);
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
    return rc;
}

static int describe_results(elsa_context *ctx, const elsa_store *s, int json)
{
    int64_t nr = 0;
    if (elsa_store_child_count(ctx, s, "/results", &nr))
        return -1;
    if (json)
        printf("},\n      \"results\": {");
    else
        printf("  results:%s\n", nr ? "" : " none");
    int rc = 0;
    for (int64_t r = 0; r < nr && !rc; r++)
        rc = describe_result(ctx, s, r, json);
    return rc;
}

/* The provenance: the creating write, then each update. */
static int describe_provenance(elsa_context *ctx, const elsa_store *s, int json)
{
    if (json)
        printf("},\n      \"provenance\": [");
    else
        printf("  provenance:\n");
    if (elsa_store_path_kind(s, "/provenance") != 1)
        return 0;
    if (json)
        printf("\n        ");
    else
        printf("    created:\n");
    int rc = print_attrs(ctx, s, "/provenance", json, "      ") ? -1 : 0;
    int64_t np = 0;
    if (!rc && elsa_store_child_count(ctx, s, "/provenance", &np))
        rc = -1;
    for (int64_t i = 0; i < np && !rc; i++) {
        char name[ELSA_STORE_STRING_MAX], group[ELSA_STORE_STRING_MAX + 16];
        if (elsa_store_child_name(ctx, s, "/provenance", i, name, sizeof name))
            return -1;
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
    return rc;
}

static int describe(elsa_context *ctx, const char *path, int json, int first, int check)
{
    elsa_store *s = NULL;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s))
        return -1;
    store_facts f = {.check = check};
    int rc = check ? verify(ctx, s, &f.verified_rows, &f.verified_results) : 0;
    if (!rc) {
        f.stale = elsa_store_stale_temporaries(path, &f.stale_bytes, f.stale_first,
                                               sizeof f.stale_first);
        if (json)
            header_json(s, path, first, &f);
        else
            rc = header_text(ctx, s, path, &f);
    }
    if (!rc)
        rc = describe_labels(ctx, s, json);
    if (!rc)
        rc = describe_results(ctx, s, json);
    if (!rc)
        rc = describe_provenance(ctx, s, json);
    if (json && !rc)
        printf("]}");
    elsa_store_close(&s);
    return rc ? -1 : 0;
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
