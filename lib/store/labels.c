/* elsa store: labels (/shapes/labels/<key>) and the labels CSV. */
#include "store/store_internal.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LABEL_CHUNK 64

static void label_path(char *buf, size_t size, const char *key)
{
    snprintf(buf, size, "/shapes/labels/%s", key);
}

static hid_t label_create(elsa_context *ctx, elsa_store *s, const char *path)
{
    hsize_t dims = (hsize_t)s->N, maxdims = H5S_UNLIMITED, chunk = LABEL_CHUNK;
    hid_t t = store_string_type(ELSA_STORE_STRING_MAX);
    hid_t sp = H5Screate_simple(1, &dims, &maxdims);
    hid_t p = store_dcpl(s, 1, &chunk, s->opts.deflate > 0 ? s->opts.deflate : 1, t, NULL);
    hid_t d = t < 0 || sp < 0 || p < 0
                  ? -1
                  : H5Dcreate2(s->file, path, t, sp, H5P_DEFAULT, p, H5P_DEFAULT);
    if (d < 0)
        store_h5_error(ctx, s, ELSA_EIO, path, "cannot create label");
    if (p >= 0)
        H5Pclose(p);
    if (sp >= 0)
        H5Sclose(sp);
    if (t >= 0)
        H5Tclose(t);
    return d;
}

/* Sets the extent of d to s->N rows when shorter. */
static int label_extend(elsa_context *ctx, elsa_store *s, hid_t d, const char *path)
{
    hid_t sp = H5Dget_space(d);
    hsize_t n = 0;
    if (sp < 0 || H5Sget_simple_extent_dims(sp, &n, NULL) < 0) {
        if (sp >= 0)
            H5Sclose(sp);
        return store_h5_error(ctx, s, ELSA_EIO, path, "cannot get the shape");
    }
    H5Sclose(sp);
    if (n < (hsize_t)s->N) {
        hsize_t dims = (hsize_t)s->N;
        if (H5Dset_extent(d, &dims) < 0)
            return store_h5_error(ctx, s, ELSA_EIO, path, "cannot extend to %lld row%s",
                                  (long long)s->N, s->N == 1 ? "" : "s");
    }
    return ELSA_OK;
}

static int label_set(elsa_context *ctx, elsa_store *s, const char *key, int64_t row,
                     const char *value)
{
    if (!s->writable)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: opened read-only; cannot set labels", s->path);
    int rc = store_check_component(ctx, "label key", key);
    if (rc)
        return elsa_error_prefix(ctx, "%s: ", s->path);
    if (strlen(value) >= ELSA_STORE_STRING_MAX)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: label %s value '%.40s...' is longer than %d bytes",
                          s->path, key, value, ELSA_STORE_STRING_MAX - 1);
    if (!store_text_ok(key, 1) || !store_text_ok(value, 0))
        return elsa_error(ctx, ELSA_EUSAGE, "%s: label %s: the key or the value is not UTF-8 "
                          "text (keys also without control characters)", s->path,
                          store_text_ok(key, 1) ? key : "(key)");
    if (row < 0 || row >= s->N)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: row %lld is out of range (N = %lld)", s->path,
                          (long long)row, (long long)s->N);
    char path[ELSA_STORE_STRING_MAX + 32];
    label_path(path, sizeof path, key);
    hid_t d;
    if (H5Lexists(s->file, path, H5P_DEFAULT) > 0) {
        d = H5Dopen2(s->file, path, H5P_DEFAULT);
        if (d < 0)
            return store_h5_error(ctx, s, ELSA_EIO, path, "cannot open label");
    } else if ((d = label_create(ctx, s, path)) < 0)
        return elsa_context_status(ctx);
    rc = label_extend(ctx, s, d, path);
    if (!rc)
        rc = store_write_string(ctx, s, d, path, ELSA_STORE_STRING_MAX, row, value);
    H5Dclose(d);
    return rc;
}

int elsa_store_label_set(elsa_context *ctx, elsa_store *s, const char *key, int64_t row,
                         const char *value)
{
    store_quiet q = store_quiet_begin();
    int rc = label_set(ctx, s, key, row, value);
    store_quiet_end(q);
    return rc;
}

static hid_t label_open(elsa_context *ctx, const elsa_store *s, const char *key, char *path,
                        size_t size)
{
    if (store_check_component(ctx, "label key", key)) {
        elsa_error_prefix(ctx, "%s: ", s->path);
        return -1;
    }
    label_path(path, size, key);
    if (H5Lexists(s->file, path, H5P_DEFAULT) <= 0) {
        elsa_error(ctx, ELSA_EINPUT, "%s: no label '%s'", s->path, key);
        return -1;
    }
    hid_t d = H5Dopen2(s->file, path, H5P_DEFAULT);
    if (d < 0)
        store_h5_error(ctx, s, ELSA_EINPUT, path, "cannot open label (corrupted store?)");
    return d;
}

int elsa_store_label_get(elsa_context *ctx, const elsa_store *s, const char *key, int64_t row,
                         char *buf, size_t size)
{
    if (row < 0 || row >= s->N)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: row %lld is out of range (N = %lld)", s->path,
                          (long long)row, (long long)s->N);
    store_quiet q = store_quiet_begin();
    char path[ELSA_STORE_STRING_MAX + 32];
    hid_t d = label_open(ctx, s, key, path, sizeof path);
    int rc = d < 0 ? elsa_context_status(ctx)
                   : store_read_string(ctx, s, d, path, ELSA_STORE_STRING_MAX, row, buf, size);
    if (d >= 0)
        H5Dclose(d);
    store_quiet_end(q);
    return rc;
}

int store_labels_extend(elsa_context *ctx, elsa_store *s)
{
    int64_t n = 0;
    int rc = elsa_store_child_count(ctx, s, "/shapes/labels", &n);
    for (int64_t i = 0; i < n && !rc; i++) {
        char key[ELSA_STORE_STRING_MAX], path[ELSA_STORE_STRING_MAX + 32];
        rc = elsa_store_child_name(ctx, s, "/shapes/labels", i, key, sizeof key);
        if (rc)
            break;
        label_path(path, sizeof path, key);
        hid_t d = H5Dopen2(s->file, path, H5P_DEFAULT);
        if (d < 0)
            return store_h5_error(ctx, s, ELSA_EIO, path, "cannot open label");
        rc = label_extend(ctx, s, d, path);
        H5Dclose(d);
    }
    return rc;
}

/* ---- values with counts ----------------------------------------------------------- */

void elsa_store_label_values_free(elsa_store_label_values **v)
{
    if (!v || !*v)
        return;
    for (int32_t i = 0; i < (*v)->n; i++)
        elsa_free((*v)->value[i]);
    elsa_free((*v)->value);
    elsa_free((*v)->count);
    elsa_free(*v);
    *v = NULL;
}

typedef struct label_pair {
    char *value;
    int64_t index;
} label_pair;

static int cmp_pair(const void *a, const void *b)
{
    return strcmp(((const label_pair *)a)->value, ((const label_pair *)b)->value);
}

/* The distinct values of a label seen so far (insertion index in seen's
 * rows) and how many rows carry each. */
typedef struct {
    store_names seen;
    int64_t *count, cap, n;
} label_tally;

static int tally_value(elsa_context *ctx, const elsa_store *s, char *v, int64_t row, void *arg)
{
    label_tally *t = arg;
    int64_t k = store_names_find(&t->seen, v);
    if (k < 0) {
        if (t->n == t->cap) {
            int64_t cap = t->cap ? 2 * t->cap : 16;
            int64_t *c = elsa_realloc(ctx, t->count, (size_t)cap, sizeof *c);
            if (!c)
                return ELSA_ENOMEM;
            t->count = c;
            t->cap = cap;
        }
        int rc = store_names_add(ctx, &t->seen, v, t->n);
        if (rc)
            return rc;
        k = t->n;
        t->count[t->n++] = 0;
    }
    t->count[k]++;
    return ELSA_OK;
}

static int label_values(elsa_context *ctx, const elsa_store *s, const char *key,
                        elsa_store_label_values **out)
{
    char path[ELSA_STORE_STRING_MAX + 32];
    hid_t d = label_open(ctx, s, key, path, sizeof path);
    if (d < 0)
        return elsa_context_status(ctx);
    label_tally tally = {{0, 0, 0, NULL, NULL}, NULL, 0, 0};
    int rc = store_texts_each(ctx, s, d, path, tally_value, &tally);
    H5Dclose(d);
    store_names seen = tally.seen;
    int64_t *count = tally.count, n = tally.n;
    elsa_store_label_values *v = NULL;
    if (!rc) {
        v = elsa_malloc(ctx, 1, sizeof *v);
        if (v) {
            v->value = elsa_malloc(ctx, (size_t)n, sizeof *v->value);
            v->count = elsa_malloc(ctx, (size_t)n, sizeof *v->count);
        }
        if (!v || !v->value || !v->count)
            rc = ELSA_ENOMEM;
    }
    if (!rc) {
        /* the distinct values, sorted, each with the count of its insertion index */
        label_pair *pairs = elsa_malloc(ctx, (size_t)n, sizeof *pairs);
        if (!pairs)
            rc = ELSA_ENOMEM;
        int64_t j = 0;
        for (int64_t i = 0; i < seen.cap && !rc; i++)
            if (seen.key[i]) {
                pairs[j].value = seen.key[i];
                pairs[j].index = seen.row[i];
                seen.key[i] = NULL; /* ownership moves to v */
                j++;
            }
        if (!rc) {
            qsort(pairs, (size_t)n, sizeof *pairs, cmp_pair);
            for (int64_t i = 0; i < n; i++) {
                v->value[i] = pairs[i].value;
                v->count[i] = count[pairs[i].index];
            }
            v->n = (int32_t)n;
        }
        elsa_free(pairs);
    }
    store_names_clear(&seen);
    elsa_free(count);
    if (rc) {
        elsa_store_label_values_free(&v);
        return rc;
    }
    *out = v;
    return ELSA_OK;
}

int elsa_store_label_values_alloc(elsa_context *ctx, const elsa_store *s, const char *key,
                                  elsa_store_label_values **out)
{
    store_quiet q = store_quiet_begin();
    int rc = label_values(ctx, s, key, out);
    store_quiet_end(q);
    return rc;
}

/* ---- the labels CSV ------------------------------------------------------------- */

void elsa_store_label_table_free(elsa_store_label_table **t)
{
    if (!t || !*t)
        return;
    elsa_store_label_table *p = *t;
    for (int32_t k = 0; k < p->n_keys; k++)
        elsa_free(p->keys[k]);
    for (int64_t i = 0; i < p->n_rows; i++) {
        elsa_free(p->names[i]);
        for (int32_t k = 0; k < p->n_keys; k++)
            elsa_free(p->values[i * p->n_keys + k]);
    }
    elsa_free(p->keys);
    elsa_free(p->names);
    elsa_free(p->values);
    elsa_free(p->lines);
    elsa_free(p);
    *t = NULL;
}

/* One parsed CSV record: fields as malloc'd strings. */
typedef struct csv_record {
    int32_t n, cap;
    char **field;
    int64_t line;   /* where the record starts */
    int quoted;     /* some field was quoted */
} csv_record;

static void record_clear(csv_record *r)
{
    for (int32_t i = 0; i < r->n; i++)
        elsa_free(r->field[i]);
    r->n = 0;
    r->quoted = 0;
}

/* The most label columns a labels CSV may have (the header's keys). */
#define LABEL_COLUMNS_MAX 4096

static int record_push(elsa_context *ctx, csv_record *r, const char *text, size_t len)
{
    if (r->n == r->cap) {
        int32_t cap = r->cap ? 2 * r->cap : 8;
        char **f = elsa_realloc(ctx, r->field, (size_t)cap, sizeof *f);
        if (!f)
            return ELSA_ENOMEM;
        r->field = f;
        r->cap = cap;
    }
    char *c = elsa_malloc(ctx, len + 1, 1);
    if (!c)
        return ELSA_ENOMEM;
    memcpy(c, text, len);
    c[len] = '\0';
    r->field[r->n++] = c;
    return ELSA_OK;
}

/* Parses the next record from text at *pos (advancing it and *line).
 * Returns 1 with a record, 0 at the end, or a negative status. */
static int csv_next(elsa_context *ctx, const char *path, const char *text, size_t size,
                    size_t *pos, int64_t *line, csv_record *r, char *scratch)
{
    record_clear(r);
    if (*pos >= size)
        return 0;
    r->line = *line;
    size_t len = 0;
    int in_quotes = 0;
    for (;;) {
        if (*pos >= size) {
            if (in_quotes)
                return elsa_error(ctx, ELSA_EINPUT, "%s: line %lld: unterminated quote", path,
                                  (long long)r->line);
            int rc = record_push(ctx, r, scratch, len);
            return rc ? rc : 1;
        }
        char c = text[(*pos)++];
        if (in_quotes) {
            if (c == '"') {
                if (*pos < size && text[*pos] == '"') {
                    (*pos)++;
                } else {
                    in_quotes = 0;
                    continue;
                }
            } else if (c == '\n')
                (*line)++;
        } else if (c == '"') {
            in_quotes = 1;
            r->quoted = 1;
            continue;
        } else if (c == ',' || c == '\n' || c == '\r') {
            if (c == '\r') {
                if (*pos < size && text[*pos] == '\n')
                    (*pos)++;
                c = '\n';
            }
            int rc = record_push(ctx, r, scratch, len);
            if (rc)
                return rc;
            if (r->n > LABEL_COLUMNS_MAX)
                return elsa_error(ctx, ELSA_EINPUT, "%s: line %lld: more than %d fields", path,
                                  (long long)r->line, LABEL_COLUMNS_MAX);
            len = 0;
            if (c == '\n') {
                (*line)++;
                return 1;
            }
            continue;
        }
        if (c == '\0')
            return elsa_error(ctx, ELSA_EINPUT, "%s: line %lld: field %d holds a NUL byte",
                              path, (long long)*line, r->n + 1);
        if (len + 1 >= ELSA_STORE_STRING_MAX)
            return elsa_error(ctx, ELSA_EINPUT,
                              "%s: line %lld: field %d is longer than %d bytes", path,
                              (long long)*line, r->n + 1, ELSA_STORE_STRING_MAX - 1);
        scratch[len++] = c;
    }
}

/* Reads the whole file into a NUL-terminated buffer. */
static int slurp(elsa_context *ctx, const char *path, char **out, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = elsa_malloc(ctx, cap, 1);
    while (buf) {
        if (n + 1 >= cap) {
            char *b = elsa_realloc(ctx, buf, cap * 2, 1);
            if (!b) {
                elsa_free(buf);
                buf = NULL;
                break;
            }
            buf = b;
            cap *= 2;
        }
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (k == 0)
            break;
    }
    int err = ferror(f);
    fclose(f);
    if (!buf)
        return ELSA_ENOMEM;
    if (err) {
        elsa_free(buf);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot read", path);
    }
    buf[n] = '\0';
    *out = buf;
    *size = n;
    return ELSA_OK;
}

static int strdup_to(elsa_context *ctx, const char *s, char **out)
{
    size_t n = strlen(s) + 1;
    *out = elsa_malloc(ctx, n, 1);
    if (!*out)
        return ELSA_ENOMEM;
    memcpy(*out, s, n);
    return ELSA_OK;
}

/* Every field of r is UTF-8 text (stores hold UTF-8); else ELSA_EINPUT
 * naming the line and field. */
static int record_text_ok(elsa_context *ctx, const char *path, const csv_record *r)
{
    for (int32_t k = 0; k < r->n; k++)
        if (!store_text_ok(r->field[k], 0))
            return elsa_error(ctx, ELSA_EINPUT, "%s: line %lld: field %d is not UTF-8 text",
                              path, (long long)r->line, k + 1);
    return ELSA_OK;
}

static int is_blank(const csv_record *r)
{
    return r->n == 1 && !r->quoted && r->field[0][0] == '\0';
}

static int label_table_read(elsa_context *ctx, const char *path, elsa_store_label_table **out)
{
    char *text = NULL, scratch[ELSA_STORE_STRING_MAX];
    size_t size = 0, pos = 0;
    int rc = slurp(ctx, path, &text, &size);
    if (rc)
        return rc;
    if (size >= 3 && (unsigned char)text[0] == 0xef && (unsigned char)text[1] == 0xbb &&
        (unsigned char)text[2] == 0xbf)
        pos = 3; /* UTF-8 byte order mark */
    int64_t line = 1;
    csv_record r = {0, 0, NULL, 0, 0};
    elsa_store_label_table *t = elsa_malloc(ctx, 1, sizeof *t);
    store_names seen = {0, 0, 0, NULL, NULL};
    int64_t cap = 0;
    if (!t) {
        elsa_free(text);
        return ELSA_ENOMEM;
    }
    /* header */
    do
        rc = csv_next(ctx, path, text, size, &pos, &line, &r, scratch);
    while (rc == 1 && is_blank(&r));
    if (rc == 0)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: empty: no header line 'name,<key>,...'", path);
    else if (rc == 1) {
        rc = record_text_ok(ctx, path, &r);
        if (rc)
            ;
        else if (strcmp(r.field[0], "name") != 0)
            rc = elsa_error(ctx, ELSA_EINPUT,
                            "%s: line %lld: the header must start with 'name', not '%s'", path,
                            (long long)r.line, r.field[0]);
        else if (r.n < 2)
            rc = elsa_error(ctx, ELSA_EINPUT,
                            "%s: line %lld: the header has no label columns after 'name'", path,
                            (long long)r.line);
        if (!rc) {
            t->keys = elsa_malloc(ctx, (size_t)r.n - 1, sizeof *t->keys);
            rc = t->keys ? ELSA_OK : ELSA_ENOMEM;
        }
        for (int32_t k = 1; k < r.n && !rc; k++) {
            if (store_check_component(ctx, "label key", r.field[k])) {
                char why[512];
                snprintf(why, sizeof why, "%s", elsa_context_message(ctx));
                rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %lld: column %d: %s", path,
                                (long long)r.line, k + 1, why);
                break;
            }
            for (int32_t j = 1; j < k; j++)
                if (!strcmp(r.field[j], r.field[k])) {
                    rc = elsa_error(ctx, ELSA_EINPUT,
                                    "%s: line %lld: label column '%s' appears twice", path,
                                    (long long)r.line, r.field[k]);
                    break;
                }
            if (!rc)
                rc = strdup_to(ctx, r.field[k], &t->keys[k - 1]);
            if (!rc)
                t->n_keys = k;
        }
    }
    int32_t nk = t->n_keys;
    /* rows */
    while (!rc) {
        rc = csv_next(ctx, path, text, size, &pos, &line, &r, scratch);
        if (rc <= 0)
            break;
        rc = ELSA_OK;
        if (is_blank(&r))
            continue;
        rc = record_text_ok(ctx, path, &r);
        if (rc)
            break;
        if (r.n != nk + 1) {
            rc = elsa_error(ctx, ELSA_EINPUT,
                            "%s: line %lld: %d fields, but the header has %d (name and %d "
                            "label%s)",
                            path, (long long)r.line, r.n, nk + 1, nk, nk == 1 ? "" : "s");
            break;
        }
        if (!r.field[0][0]) {
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %lld: empty name", path,
                            (long long)r.line);
            break;
        }
        int64_t prev = store_names_find(&seen, r.field[0]);
        if (prev >= 0) {
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %lld: name '%s' repeats line %lld",
                            path, (long long)r.line, r.field[0], (long long)t->lines[prev]);
            break;
        }
        if (t->n_rows == cap) {
            int64_t c2 = cap ? 2 * cap : 64;
            char **names = elsa_realloc(ctx, t->names, (size_t)c2, sizeof *names);
            if (names)
                t->names = names;
            char **values = elsa_realloc(ctx, t->values, (size_t)(c2 * nk), sizeof *values);
            if (values)
                t->values = values;
            int64_t *lines = elsa_realloc(ctx, t->lines, (size_t)c2, sizeof *lines);
            if (lines)
                t->lines = lines;
            if (!names || !values || !lines) {
                rc = ELSA_ENOMEM;
                break;
            }
            cap = c2;
        }
        int64_t i = t->n_rows;
        rc = store_names_add(ctx, &seen, r.field[0], i);
        if (rc)
            break;
        /* take ownership of the fields */
        t->names[i] = r.field[0];
        for (int32_t k = 0; k < nk; k++)
            t->values[i * nk + k] = r.field[k + 1];
        t->lines[i] = r.line;
        r.n = 0;
        t->n_rows++;
    }
    record_clear(&r);
    elsa_free(r.field);
    store_names_clear(&seen);
    elsa_free(text);
    if (rc) {
        elsa_store_label_table_free(&t);
        return rc;
    }
    *out = t;
    return ELSA_OK;
}

int elsa_store_label_table_read(elsa_context *ctx, const char *path,
                                elsa_store_label_table **out)
{
    return label_table_read(ctx, path, out);
}
