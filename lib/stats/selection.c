/* elsa stats: row selection by labels. */
#include "stats/selection.h"

#include <stdio.h>
#include <string.h>

void elsa_stats_selection_free(elsa_stats_selection **sel)
{
    if (!sel || !*sel)
        return;
    elsa_free((*sel)->rows);
    elsa_free(*sel);
    *sel = NULL;
}

/* Appends the label keys of s to buf (", "-separated). */
static void list_keys(elsa_context *ctx, const elsa_store *s, char *buf, size_t size)
{
    int64_t n = 0;
    buf[0] = '\0';
    if (elsa_store_child_count(ctx, s, "/shapes/labels", &n))
        return;
    size_t used = 0;
    for (int64_t i = 0; i < n && used + 8 < size; i++) {
        char key[ELSA_STORE_STRING_MAX];
        if (elsa_store_child_name(ctx, s, "/shapes/labels", i, key, sizeof key))
            return;
        int w = snprintf(buf + used, size - used, "%s%s", i ? ", " : "", key);
        if (w < 0 || (size_t)w >= size - used)
            break;
        used += (size_t)w;
    }
    if (n == 0)
        snprintf(buf, size, "none");
}

/* Splits "key=value" or "key!=value" into key and value buffers, *negate
 * telling which; EUSAGE when malformed. */
static int split(elsa_context *ctx, const char *cond, char *key, char *value, int *negate)
{
    const char *eq = strchr(cond, '=');
    *negate = eq && eq > cond && eq[-1] == '!';
    if (!eq || eq - *negate == cond || !eq[1])
        return elsa_error(ctx, ELSA_EUSAGE, "selection '%s': need KEY=VALUE or KEY!=VALUE",
                          cond);
    size_t kl = (size_t)(eq - cond) - (size_t)*negate, vl = strlen(eq + 1);
    if (kl >= ELSA_STORE_STRING_MAX || vl >= ELSA_STORE_STRING_MAX * 4)
        return elsa_error(ctx, ELSA_EUSAGE, "selection '%s': too long", cond);
    memcpy(key, cond, kl);
    key[kl] = '\0';
    memcpy(value, eq + 1, vl + 1);
    return ELSA_OK;
}

/* 1 when label equals one of the comma-separated alternatives in value. */
static int matches(const char *label, const char *value)
{
    size_t ll = strlen(label);
    for (const char *p = value;;) {
        const char *c = strchr(p, ',');
        size_t len = c ? (size_t)(c - p) : strlen(p);
        if (len == ll && strncmp(p, label, len) == 0)
            return 1;
        if (!c)
            return 0;
        p = c + 1;
    }
}

/* Checks that every alternative of value occurs among the label's values. */
static int check_values(elsa_context *ctx, const elsa_store *s, const char *key,
                        const char *value)
{
    elsa_store_label_values *v = NULL;
    int rc = elsa_store_label_values_alloc(ctx, s, key, &v);
    if (rc)
        return rc;
    for (const char *p = value; !rc;) {
        const char *c = strchr(p, ',');
        size_t len = c ? (size_t)(c - p) : strlen(p);
        int found = 0;
        for (int32_t i = 0; i < v->n && !found; i++)
            found = strlen(v->value[i]) == len && strncmp(v->value[i], p, len) == 0;
        if (!found) {
            char list[600];
            size_t used = 0;
            list[0] = '\0';
            for (int32_t i = 0; i < v->n && used + 8 < sizeof list; i++) {
                int w = snprintf(list + used, sizeof list - used, "%s%s (%lld)", i ? ", " : "",
                                 v->value[i][0] ? v->value[i] : "\"\"", (long long)v->count[i]);
                if (w < 0 || (size_t)w >= sizeof list - used)
                    break;
                used += (size_t)w;
            }
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: no row has %s = '%.*s' (values: %s)",
                            elsa_store_path(s), key, (int)len, p, list);
        }
        if (!c)
            break;
        p = c + 1;
    }
    elsa_store_label_values_free(&v);
    return rc;
}

int elsa_stats_selection_all(elsa_context *ctx, const elsa_store *s, elsa_stats_selection **out)
{
    return elsa_stats_selection_alloc(ctx, s, 0, NULL, out);
}

int elsa_stats_selection_alloc(elsa_context *ctx, const elsa_store *s, int n_where,
                               const char *const *where, elsa_stats_selection **out)
{
    const int64_t N = elsa_store_N(s);
    if (N < 1)
        return elsa_error(ctx, ELSA_EINPUT, "%s: the store has no rows", elsa_store_path(s));
    if (n_where < 0 || (n_where > 0 && !where))
        return elsa_error(ctx, ELSA_EUSAGE, "selection: bad arguments");
    elsa_stats_selection *sel = elsa_malloc(ctx, 1, sizeof *sel);
    if (!sel)
        return ELSA_ENOMEM;
    sel->rows = elsa_malloc(ctx, (size_t)N, sizeof *sel->rows);
    uint8_t *keep = elsa_malloc(ctx, (size_t)N, 1);
    char *key = elsa_malloc(ctx, ELSA_STORE_STRING_MAX, 1);
    char *value = elsa_malloc(ctx, ELSA_STORE_STRING_MAX * 4, 1);
    char *label = elsa_malloc(ctx, ELSA_STORE_STRING_MAX, 1);
    int rc = (sel->rows && keep && key && value && label) ? ELSA_OK : ELSA_ENOMEM;
    if (!rc)
        memset(keep, 1, (size_t)N);
    size_t used = 0;
    for (int c = 0; c < n_where && !rc; c++) {
        int negate = 0;
        rc = split(ctx, where[c], key, value, &negate);
        if (rc)
            break;
        char path[ELSA_STORE_STRING_MAX + 32];
        snprintf(path, sizeof path, "/shapes/labels/%s", key);
        if (strchr(key, '/') || elsa_store_path_kind(s, path) != 2) {
            char keys[600];
            list_keys(ctx, s, keys, sizeof keys);
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: no label '%s' (labels: %s)",
                            elsa_store_path(s), key, keys);
            break;
        }
        rc = check_values(ctx, s, key, value);
        for (int64_t i = 0; i < N && !rc; i++) {
            if (!keep[i])
                continue;
            rc = elsa_store_label_get(ctx, s, key, i, label, ELSA_STORE_STRING_MAX);
            if (!rc && matches(label, value) == negate)
                keep[i] = 0;
        }
        int w = snprintf(sel->where + used, sizeof sel->where - used, "%s%s", c ? ";" : "",
                         where[c]);
        if (!rc && (w < 0 || (size_t)w >= sizeof sel->where - used))
            rc = elsa_error(ctx, ELSA_EUSAGE, "selection: the conditions are too long");
        else if (!rc)
            used += (size_t)w;
    }
    if (!rc) {
        sel->n = 0;
        for (int64_t i = 0; i < N; i++)
            if (keep[i])
                sel->rows[sel->n++] = i;
        if (sel->n == 0)
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: no row meets %s", elsa_store_path(s),
                            sel->where);
    }
    elsa_free(keep);
    elsa_free(key);
    elsa_free(value);
    elsa_free(label);
    if (rc) {
        elsa_stats_selection_free(&sel);
        return rc;
    }
    *out = sel;
    return ELSA_OK;
}

int elsa_stats_selection_groups(elsa_context *ctx, const elsa_store *s,
                                const elsa_stats_selection *sel, const char *key,
                                int32_t *group, int32_t *n_values)
{
    if (!s || !sel || !key || !group)
        return elsa_error(ctx, ELSA_EUSAGE, "selection groups: NULL argument");
    char path[ELSA_STORE_STRING_MAX + 32];
    snprintf(path, sizeof path, "/shapes/labels/%s", key);
    if (!*key || strchr(key, '/') || strlen(key) >= ELSA_STORE_STRING_MAX ||
        elsa_store_path_kind(s, path) != 2) {
        char keys[600];
        list_keys(ctx, s, keys, sizeof keys);
        return elsa_error(ctx, ELSA_EINPUT, "%s: no label '%s' (labels: %s)", elsa_store_path(s),
                          key, keys);
    }
    elsa_store_label_values *v = NULL;
    char *label = elsa_malloc(ctx, ELSA_STORE_STRING_MAX, 1);
    int rc = label ? elsa_store_label_values_alloc(ctx, s, key, &v) : ELSA_ENOMEM;
    for (int64_t i = 0; i < sel->n && !rc; i++) {
        rc = elsa_store_label_get(ctx, s, key, sel->rows[i], label, ELSA_STORE_STRING_MAX);
        int32_t lo = 0, hi = rc ? 0 : v->n; /* the values are sorted: bisect */
        while (lo < hi) {
            int32_t mid = lo + (hi - lo) / 2;
            if (strcmp(v->value[mid], label) < 0)
                lo = mid + 1;
            else
                hi = mid;
        }
        if (!rc && (lo == v->n || strcmp(v->value[lo], label)))
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: label '%s' of row %lld: '%s' is not among "
                            "its values (damaged label)", elsa_store_path(s), key,
                            (long long)sel->rows[i], label);
        if (!rc)
            group[i] = label[0] ? lo : -1;
    }
    if (!rc && n_values)
        *n_values = v->n;
    elsa_store_label_values_free(&v);
    elsa_free(label);
    return rc;
}

void elsa_stats_result_name(const char *base, const elsa_stats_selection *sel, char *buf,
                            size_t size)
{
    if (!sel || !sel->where[0])
        snprintf(buf, size, "%s", base);
    else
        snprintf(buf, size, "%s-%s", base, sel->where);
    for (char *p = buf; *p; p++)
        if (*p == '/')
            *p = '_';
}
