/* elsa store: the row names' index. */
#include "store/store_internal.h"

#include <string.h>

static uint64_t name_hash(const char *s)
{
    uint64_t h = 1469598103934665603ull;
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 1099511628211ull;
    return h;
}

void store_names_clear(store_names *nm)
{
    if (nm->key)
        for (int64_t i = 0; i < nm->cap; i++)
            elsa_free(nm->key[i]);
    elsa_free(nm->key);
    elsa_free(nm->row);
    memset(nm, 0, sizeof *nm);
}

int64_t store_names_find(const store_names *nm, const char *name)
{
    if (!nm->cap)
        return -1;
    uint64_t mask = (uint64_t)nm->cap - 1;
    for (uint64_t i = name_hash(name) & mask;; i = (i + 1) & mask) {
        if (!nm->key[i])
            return -1;
        if (!strcmp(nm->key[i], name))
            return nm->row[i];
    }
}

static void names_put(store_names *nm, char *key, int64_t row)
{
    uint64_t mask = (uint64_t)nm->cap - 1;
    uint64_t i = name_hash(key) & mask;
    while (nm->key[i])
        i = (i + 1) & mask;
    nm->key[i] = key;
    nm->row[i] = row;
}

int store_names_add(elsa_context *ctx, store_names *nm, const char *name, int64_t row)
{
    if (2 * (nm->n + 1) > nm->cap) {
        int64_t cap = nm->cap ? 2 * nm->cap : 64;
        char **key = elsa_malloc(ctx, (size_t)cap, sizeof *key);
        int64_t *rows = elsa_malloc(ctx, (size_t)cap, sizeof *rows);
        if (!key || !rows) {
            elsa_free(key);
            elsa_free(rows);
            return ELSA_ENOMEM;
        }
        store_names old = *nm;
        nm->key = key;
        nm->row = rows;
        nm->cap = cap;
        for (int64_t i = 0; i < old.cap; i++)
            if (old.key[i])
                names_put(nm, old.key[i], old.row[i]);
        elsa_free(old.key);
        elsa_free(old.row);
    }
    size_t n = strlen(name) + 1;
    char *copy = elsa_malloc(ctx, n, 1);
    if (!copy)
        return ELSA_ENOMEM;
    memcpy(copy, name, n);
    names_put(nm, copy, row);
    nm->n++;
    return ELSA_OK;
}

int store_texts_each(elsa_context *ctx, const elsa_store *s, hid_t d, const char *path,
                     store_text_visit visit, void *arg)
{
    const int64_t block = 1024;
    char *buf = elsa_malloc(ctx, (size_t)block, ELSA_STORE_STRING_MAX);
    if (!buf)
        return ELSA_ENOMEM;
    hid_t t = store_string_type(ELSA_STORE_STRING_MAX);
    hid_t fs = H5Dget_space(d);
    int rc = ELSA_OK;
    for (int64_t r0 = 0; r0 < s->N && !rc; r0 += block) {
        hsize_t start = (hsize_t)r0, count = (hsize_t)(s->N - r0 < block ? s->N - r0 : block);
        hid_t ms = H5Screate_simple(1, &count, NULL);
        if (ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
            H5Dread(d, t, ms, fs, H5P_DEFAULT, buf) < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, path,
                                "cannot read rows %lld..%lld (corrupted store?)", (long long)r0,
                                (long long)(r0 + (int64_t)count - 1));
        if (ms >= 0)
            H5Sclose(ms);
        for (hsize_t i = 0; i < count && !rc; i++) {
            char *text = buf + i * ELSA_STORE_STRING_MAX;
            text[ELSA_STORE_STRING_MAX - 1] = '\0';
            rc = visit(ctx, s, text, r0 + (int64_t)i, arg);
        }
    }
    if (fs >= 0)
        H5Sclose(fs);
    if (t >= 0)
        H5Tclose(t);
    elsa_free(buf);
    return rc;
}

/* Indexes a name, the first row of a repeated one kept. */
static int index_name(elsa_context *ctx, const elsa_store *s, char *name, int64_t row, void *arg)
{
    store_names *nm = arg;
    return store_names_find(nm, name) < 0 ? store_names_add(ctx, nm, name, row) : ELSA_OK;
}

int store_names_load(elsa_context *ctx, const elsa_store *s)
{
    store_names *nm = &s->cache->names;
    if (nm->loaded)
        return ELSA_OK;
    int rc = store_texts_each(ctx, s, s->d_names, "/shapes/names", index_name, nm);
    if (rc)
        store_names_clear(nm);
    else
        nm->loaded = 1;
    return rc;
}

int elsa_store_row_index(elsa_context *ctx, const elsa_store *s, const char *name, int64_t *row)
{
    store_quiet q = store_quiet_begin();
    int rc = store_names_load(ctx, s);
    store_quiet_end(q);
    if (rc)
        return rc;
    int64_t r = store_names_find(&s->cache->names, name);
    if (r < 0)
        return elsa_error(ctx, ELSA_EINPUT, "%s: no row named '%s'", s->path, name);
    *row = r;
    return ELSA_OK;
}
