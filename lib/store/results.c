/* elsa store: results (/results/<name>/<dataset>), objects and attributes by
 * path, provenance. */
#include "store/store_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- paths ---------------------------------------------------------------- */

/* 1 when every component of the absolute path exists as a link. */
static int path_exists(hid_t file, const char *path)
{
    if (!path || path[0] != '/')
        return 0;
    if (!path[1])
        return 1;
    char buf[2048];
    size_t n = strlen(path);
    if (n >= sizeof buf)
        return 0;
    memcpy(buf, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            if (H5Lexists(file, buf, H5P_DEFAULT) <= 0)
                return 0;
            buf[i] = c;
        }
    }
    return 1;
}

static int path_kind(const elsa_store *s, const char *path)
{
    if (!path_exists(s->file, path))
        return 0;
    hid_t o = H5Oopen(s->file, path, H5P_DEFAULT);
    if (o < 0)
        return 0;
    H5I_type_t t = H5Iget_type(o);
    H5Oclose(o);
    return t == H5I_GROUP ? 1 : t == H5I_DATASET ? 2 : 0;
}

int elsa_store_path_kind(const elsa_store *s, const char *path)
{
    store_quiet q = store_quiet_begin();
    int k = path_kind(s, path);
    H5Eclear2(H5E_DEFAULT);
    store_quiet_end(q);
    return k;
}

static hid_t open_object(elsa_context *ctx, const elsa_store *s, const char *path)
{
    if (!path_exists(s->file, path)) {
        elsa_error(ctx, ELSA_EINPUT, "%s: %s: no such group or dataset", s->path, path);
        return -1;
    }
    hid_t o = H5Oopen(s->file, path, H5P_DEFAULT);
    if (o < 0)
        store_h5_error(ctx, s, ELSA_EINPUT, path, "cannot open (corrupted store?)");
    return o;
}

/* ---- children ----------------------------------------------------------------- */

static int child_count(elsa_context *ctx, const elsa_store *s, const char *path, int64_t *n)
{
    *n = 0;
    if (path_kind(s, path) != 1) {
        H5Eclear2(H5E_DEFAULT);
        return ELSA_OK;
    }
    hid_t g = H5Gopen2(s->file, path, H5P_DEFAULT);
    H5G_info_t info;
    int rc = ELSA_OK;
    if (g < 0 || H5Gget_info(g, &info) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, path, "cannot list (corrupted store?)");
    else
        *n = (int64_t)info.nlinks;
    if (g >= 0)
        H5Gclose(g);
    return rc;
}

int elsa_store_child_count(elsa_context *ctx, const elsa_store *s, const char *path, int64_t *n)
{
    store_quiet q = store_quiet_begin();
    int rc = child_count(ctx, s, path, n);
    store_quiet_end(q);
    return rc;
}

int elsa_store_child_name(elsa_context *ctx, const elsa_store *s, const char *path, int64_t i,
                          char *buf, size_t size)
{
    store_quiet q = store_quiet_begin();
    int rc = ELSA_OK;
    hid_t g = path_kind(s, path) == 1 ? H5Gopen2(s->file, path, H5P_DEFAULT) : -1;
    ssize_t n = g < 0 ? -1
                      : H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, (hsize_t)i, buf,
                                           size, H5P_DEFAULT);
    if (n < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, path, "no child %lld", (long long)i);
    else if ((size_t)n >= size)
        rc = elsa_error(ctx, ELSA_EUSAGE, "%s: %s: child %lld: name longer than the buffer",
                        s->path, path, (long long)i);
    if (g >= 0)
        H5Gclose(g);
    store_quiet_end(q);
    return rc;
}

/* ---- attributes ---------------------------------------------------------------- */

int elsa_store_attr_count(elsa_context *ctx, const elsa_store *s, const char *path, int64_t *n)
{
    store_quiet q = store_quiet_begin();
    hid_t o = open_object(ctx, s, path);
    int rc = o < 0 ? elsa_context_status(ctx) : ELSA_OK;
    if (o >= 0) {
        H5O_info_t info;
        if (H5Oget_info2(o, &info, H5O_INFO_NUM_ATTRS) < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, path, "cannot count attributes");
        else
            *n = (int64_t)info.num_attrs;
        H5Oclose(o);
    }
    store_quiet_end(q);
    return rc;
}

int elsa_store_attr_name(elsa_context *ctx, const elsa_store *s, const char *path, int64_t i,
                         char *buf, size_t size)
{
    store_quiet q = store_quiet_begin();
    hid_t o = open_object(ctx, s, path);
    int rc = o < 0 ? elsa_context_status(ctx) : ELSA_OK;
    if (o >= 0) {
        ssize_t n = H5Aget_name_by_idx(o, ".", H5_INDEX_NAME, H5_ITER_INC, (hsize_t)i, buf, size,
                                       H5P_DEFAULT);
        if (n < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, path, "no attribute %lld", (long long)i);
        else if ((size_t)n >= size)
            rc = elsa_error(ctx, ELSA_EUSAGE, "%s: %s: attribute %lld: name longer than the "
                                              "buffer",
                            s->path, path, (long long)i);
        H5Oclose(o);
    }
    store_quiet_end(q);
    return rc;
}

/* Formats a numeric attribute (up to 64 values) as text. */
static int numeric_text(hid_t a, hid_t ft, char *buf, size_t size)
{
    hid_t sp = H5Aget_space(a);
    hssize_t n = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
    if (sp >= 0)
        H5Sclose(sp);
    if (n < 1 || n > 64)
        return -1;
    size_t used = 0;
    if (size)
        buf[0] = '\0';
    if (H5Tget_class(ft) == H5T_INTEGER) {
        long long v[64];
        if (H5Aread(a, H5T_NATIVE_LLONG, v) < 0)
            return -1;
        for (hssize_t i = 0; i < n && used < size; i++)
            used += (size_t)snprintf(buf + used, size - used, "%s%lld", i ? ", " : "", v[i]);
    } else {
        double v[64];
        if (H5Aread(a, H5T_NATIVE_DOUBLE, v) < 0)
            return -1;
        for (hssize_t i = 0; i < n && used < size; i++)
            used += (size_t)snprintf(buf + used, size - used, "%s%.17g", i ? ", " : "", v[i]);
    }
    return 1;
}

static int attr_get(elsa_context *ctx, const elsa_store *s, const char *path, const char *key,
                    char *buf, size_t size, double *number)
{
    hid_t o = open_object(ctx, s, path);
    if (o < 0)
        return elsa_context_status(ctx);
    int rc = ELSA_OK;
    if (H5Aexists(o, key) <= 0) {
        H5Oclose(o);
        H5Eclear2(H5E_DEFAULT);
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: no attribute '%s'", s->path, path, key);
    }
    hid_t a = H5Aopen(o, key, H5P_DEFAULT);
    hid_t ft = a < 0 ? -1 : H5Aget_type(a);
    H5T_class_t cls = ft < 0 ? H5T_NO_CLASS : H5Tget_class(ft);
    if (ft < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, path, "attribute '%s' unreadable", key);
    else if (number) {
        hid_t sp = H5Aget_space(a);
        hssize_t n = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
        if (sp >= 0)
            H5Sclose(sp);
        if ((cls != H5T_INTEGER && cls != H5T_FLOAT) || n != 1)
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: %s: attribute '%s' is not a number", s->path,
                            path, key);
        else if (H5Aread(a, H5T_NATIVE_DOUBLE, number) < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, path, "attribute '%s' unreadable", key);
    } else if (cls == H5T_STRING) {
        if (store_read_string_attr(o, key, buf, size) != 1)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, path, "attribute '%s' unreadable", key);
    } else if (cls == H5T_INTEGER || cls == H5T_FLOAT) {
        if (numeric_text(a, ft, buf, size) != 1)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, path,
                                "attribute '%s' unreadable or longer than 64 numbers", key);
    } else
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: %s: attribute '%s' is neither text nor numbers",
                        s->path, path, key);
    if (ft >= 0)
        H5Tclose(ft);
    if (a >= 0)
        H5Aclose(a);
    H5Oclose(o);
    return rc;
}

int elsa_store_attr_get(elsa_context *ctx, const elsa_store *s, const char *path,
                        const char *key, char *buf, size_t size)
{
    store_quiet q = store_quiet_begin();
    int rc = attr_get(ctx, s, path, key, buf, size, NULL);
    store_quiet_end(q);
    return rc;
}

int elsa_store_attr_get_double(elsa_context *ctx, const elsa_store *s, const char *path,
                               const char *key, double *value)
{
    store_quiet q = store_quiet_begin();
    int rc = attr_get(ctx, s, path, key, NULL, 0, value);
    store_quiet_end(q);
    return rc;
}

static int under(const char *path, const char *prefix)
{
    size_t n = strlen(prefix);
    return strncmp(path, prefix, n) == 0 && (path[n] == '\0' || path[n] == '/');
}

/* Creates /results/<name> when missing; returns its kind-checked group. */
static hid_t result_group(elsa_context *ctx, elsa_store *s, const char *name, int create)
{
    char path[ELSA_STORE_STRING_MAX + 16];
    snprintf(path, sizeof path, "/results/%s", name);
    if (path_kind(s, "/results") == 0) {
        if (!create) {
            elsa_error(ctx, ELSA_EINPUT, "%s: no result '%s'", s->path, name);
            return -1;
        }
        hid_t r = H5Gcreate2(s->file, "/results", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (r < 0) {
            store_h5_error(ctx, s, ELSA_EIO, "/results", "cannot create group");
            return -1;
        }
        H5Gclose(r);
    }
    int k = path_kind(s, path);
    if (k == 1)
        return H5Gopen2(s->file, path, H5P_DEFAULT);
    if (k == 2) {
        elsa_error(ctx, ELSA_EINPUT, "%s: %s is a dataset, not a result group", s->path, path);
        return -1;
    }
    if (!create) {
        elsa_error(ctx, ELSA_EINPUT, "%s: no result '%s'", s->path, name);
        return -1;
    }
    hid_t g = H5Gcreate2(s->file, path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
        store_h5_error(ctx, s, ELSA_EIO, path, "cannot create group");
    return g;
}

static int attr_set(elsa_context *ctx, elsa_store *s, const char *path, const char *key,
                    const char *text, const double *number)
{
    if (!s->writable)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: opened read-only; cannot write attributes",
                          s->path);
    if (!path || !(under(path, "/results") || under(path, "/provenance")))
        return elsa_error(ctx, ELSA_EUSAGE,
                          "%s: attributes are written only under /results and /provenance, "
                          "not at '%s'",
                          s->path, path ? path : "(null)");
    int rc = store_check_component(ctx, "attribute name", key);
    if (rc)
        return elsa_error_prefix(ctx, "%s: %s: ", s->path, path);
    /* /results/<name> is created on demand */
    const char *rest = path + strlen("/results/");
    if (under(path, "/results") && strlen(path) > strlen("/results/") && !strchr(rest, '/') &&
        path_kind(s, path) == 0) {
        if (store_check_component(ctx, "result name", rest))
            return elsa_error_prefix(ctx, "%s: ", s->path);
        hid_t g = result_group(ctx, s, rest, 1);
        if (g < 0)
            return elsa_context_status(ctx);
        H5Gclose(g);
    }
    if (!strcmp(path, s->prov_path) && !s->prov_made) {
        hid_t g = store_provenance_group(ctx, s);
        if (g < 0)
            return elsa_context_status(ctx);
        H5Gclose(g);
    }
    hid_t o = open_object(ctx, s, path);
    if (o < 0)
        return elsa_context_status(ctx);
    rc = text ? store_attr_string(ctx, s, o, path, key, text)
              : store_attr_double(ctx, s, o, path, key, *number);
    H5Oclose(o);
    return rc;
}

int elsa_store_attr_set(elsa_context *ctx, elsa_store *s, const char *path, const char *key,
                        const char *value)
{
    store_quiet q = store_quiet_begin();
    int rc = attr_set(ctx, s, path, key, value ? value : "", NULL);
    store_quiet_end(q);
    return rc;
}

int elsa_store_attr_set_double(elsa_context *ctx, elsa_store *s, const char *path,
                               const char *key, double value)
{
    store_quiet q = store_quiet_begin();
    int rc = attr_set(ctx, s, path, key, NULL, &value);
    store_quiet_end(q);
    return rc;
}

/* ---- provenance ------------------------------------------------------------------- */

hid_t store_provenance_group(elsa_context *ctx, elsa_store *s)
{
    if (path_kind(s, "/provenance") == 0) {
        hid_t p = H5Gcreate2(s->file, "/provenance", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (p < 0) {
            store_h5_error(ctx, s, ELSA_EIO, "/provenance", "cannot create group");
            return -1;
        }
        H5Gclose(p);
    }
    hid_t g;
    if (path_kind(s, s->prov_path) == 1)
        g = H5Gopen2(s->file, s->prov_path, H5P_DEFAULT);
    else
        g = H5Gcreate2(s->file, s->prov_path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
        store_h5_error(ctx, s, ELSA_EIO, s->prov_path, "cannot open or create group");
    else
        s->prov_made = 1;
    return g;
}

int elsa_store_provenance_set(elsa_context *ctx, elsa_store *s, const char *key,
                              const char *value)
{
    if (!s->writable)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: opened read-only; cannot record provenance",
                          s->path);
    store_quiet q = store_quiet_begin();
    int rc = store_check_component(ctx, "provenance key", key);
    if (rc)
        elsa_error_prefix(ctx, "%s: ", s->path);
    hid_t g = rc ? -1 : store_provenance_group(ctx, s);
    if (!rc && g < 0)
        rc = elsa_context_status(ctx);
    if (!rc)
        rc = store_attr_string(ctx, s, g, s->prov_path, key, value ? value : "");
    if (g >= 0)
        H5Gclose(g);
    store_quiet_end(q);
    return rc;
}

const char *elsa_store_provenance_path(const elsa_store *s)
{
    return s->prov_path;
}

/* ---- results --------------------------------------------------------------------- */

static int result_names(elsa_context *ctx, const elsa_store *s, const char *name,
                        const char *dataset, char *path, size_t size)
{
    if (store_check_component(ctx, "result name", name) ||
        store_check_component(ctx, "result dataset", dataset))
        return elsa_error_prefix(ctx, "%s: ", s->path);
    snprintf(path, size, "/results/%s/%s", name, dataset);
    return ELSA_OK;
}

static int check_dims(elsa_context *ctx, const elsa_store *s, int rank, const int64_t *dims)
{
    if (rank < 1 || rank > ELSA_STORE_MAX_RANK)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: result rank %d is not in 1..%d", s->path, rank,
                          ELSA_STORE_MAX_RANK);
    for (int i = 0; i < rank; i++)
        if (dims[i] < 1)
            return elsa_error(ctx, ELSA_EUSAGE, "%s: result dimension %d is %lld, not positive",
                              s->path, i, (long long)dims[i]);
    return ELSA_OK;
}

static int result_create(elsa_context *ctx, elsa_store *s, const char *name,
                         const char *dataset, int rank, const int64_t *dims)
{
    if (!s->writable)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: opened read-only; cannot write results",
                          s->path);
    char path[2 * ELSA_STORE_STRING_MAX + 16];
    int rc = result_names(ctx, s, name, dataset, path, sizeof path);
    if (!rc)
        rc = check_dims(ctx, s, rank, dims);
    if (rc)
        return rc;
    hid_t g = result_group(ctx, s, name, 1);
    if (g < 0)
        return elsa_context_status(ctx);
    if (H5Lexists(g, dataset, H5P_DEFAULT) > 0 && H5Ldelete(g, dataset, H5P_DEFAULT) < 0) {
        H5Gclose(g);
        return store_h5_error(ctx, s, ELSA_EIO, path, "cannot replace");
    }
    hsize_t hd[ELSA_STORE_MAX_RANK], chunk[ELSA_STORE_MAX_RANK];
    size_t row_bytes = 8;
    for (int i = 0; i < rank; i++) {
        hd[i] = chunk[i] = (hsize_t)dims[i];
        if (i > 0)
            row_bytes *= (size_t)dims[i];
    }
    hsize_t rows = 65536 / row_bytes;
    chunk[0] = rows < 1 ? 1 : rows > hd[0] ? hd[0] : rows;
    double nan = NAN;
    hid_t sp = H5Screate_simple(rank, hd, NULL);
    hid_t p = store_dcpl(s, rank, chunk, -1, H5T_IEEE_F64LE, &nan);
    hid_t d = sp < 0 || p < 0 ? -1
                              : H5Dcreate2(g, dataset, H5T_IEEE_F64LE, sp, H5P_DEFAULT, p,
                                           H5P_DEFAULT);
    if (d < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, path, "cannot create dataset");
    if (d >= 0)
        H5Dclose(d);
    if (p >= 0)
        H5Pclose(p);
    if (sp >= 0)
        H5Sclose(sp);
    H5Gclose(g);
    return rc;
}

int elsa_store_result_create(elsa_context *ctx, elsa_store *s, const char *name,
                             const char *dataset, int rank, const int64_t *dims)
{
    store_quiet q = store_quiet_begin();
    int rc = result_create(ctx, s, name, dataset, rank, dims);
    store_quiet_end(q);
    return rc;
}

/* Opens a result dataset and returns its rank and dims. */
static hid_t result_open(elsa_context *ctx, const elsa_store *s, const char *name,
                         const char *dataset, char *path, size_t size, int *rank,
                         hsize_t *dims)
{
    if (result_names(ctx, s, name, dataset, path, size))
        return -1;
    int k = path_kind(s, path);
    if (k != 2) {
        H5Eclear2(H5E_DEFAULT);
        elsa_error(ctx, ELSA_EINPUT, "%s: no result dataset %s", s->path, path);
        return -1;
    }
    hid_t d = H5Dopen2(s->file, path, H5P_DEFAULT);
    if (d < 0) {
        store_h5_error(ctx, s, ELSA_EINPUT, path, "cannot open (corrupted store?)");
        return -1;
    }
    int r = 0;
    if (store_dataset_shape(d, H5T_FLOAT, 1, ELSA_STORE_MAX_RANK, &r, dims)) {
        H5Dclose(d);
        store_h5_error(ctx, s, ELSA_EINPUT, path,
                       "not a floating-point dataset of rank 1..%d", ELSA_STORE_MAX_RANK);
        return -1;
    }
    /* a committed result was written whole (a session's own may be in
     * progress) */
    if (!s->writable && store_check_written(ctx, s, d, path)) {
        H5Dclose(d);
        return -1;
    }
    *rank = r;
    return d;
}

/* Reads or writes rows [row0, row0+count) of an open result dataset. */
static int result_rows_io(elsa_context *ctx, const elsa_store *s, hid_t d, const char *path,
                          int rank, const hsize_t *dims, int64_t row0, int64_t count,
                          double *data, int write)
{
    if (row0 < 0 || count < 0 || (hsize_t)(row0 + count) > dims[0])
        return elsa_error(ctx, ELSA_EUSAGE, "%s: %s: rows %lld..%lld are out of range (%llu)",
                          s->path, path, (long long)row0, (long long)(row0 + count - 1),
                          (unsigned long long)dims[0]);
    if (count == 0)
        return ELSA_OK;
    hsize_t start[ELSA_STORE_MAX_RANK] = {0}, cnt[ELSA_STORE_MAX_RANK];
    start[0] = (hsize_t)row0;
    cnt[0] = (hsize_t)count;
    for (int i = 1; i < rank; i++)
        cnt[i] = dims[i];
    /* memory shaped as the selection: HDF5's fast path (see rows.c read_block) */
    hid_t fs = H5Dget_space(d), ms = H5Screate_simple(rank, cnt, NULL);
    int rc = ELSA_OK;
    herr_t e = fs < 0 || ms < 0 ? -1
                                : H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL);
    if (e >= 0)
        e = write ? H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, data)
                  : H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, data);
    if (e < 0)
        rc = write ? store_h5_error(ctx, s, ELSA_EIO, path, "cannot write rows %lld..%lld",
                                    (long long)row0, (long long)(row0 + count - 1))
                   : store_h5_error(ctx, s, ELSA_EINPUT, path,
                                    "cannot read rows %lld..%lld (corrupted store?)",
                                    (long long)row0, (long long)(row0 + count - 1));
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    return rc;
}

static int result_rows(elsa_context *ctx, const elsa_store *s, const char *name,
                       const char *dataset, int64_t row0, int64_t count, double *data,
                       int write)
{
    if (write && !s->writable)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: opened read-only; cannot write results",
                          s->path);
    char path[2 * ELSA_STORE_STRING_MAX + 16];
    hsize_t dims[ELSA_STORE_MAX_RANK];
    int rank = 0;
    hid_t d = result_open(ctx, s, name, dataset, path, sizeof path, &rank, dims);
    if (d < 0)
        return elsa_context_status(ctx);
    if (count < 0) { /* everything */
        row0 = 0;
        count = (int64_t)dims[0];
    }
    int rc = result_rows_io(ctx, s, d, path, rank, dims, row0, count, data, write);
    H5Dclose(d);
    return rc;
}

int elsa_store_result_write_rows(elsa_context *ctx, elsa_store *s, const char *name,
                                 const char *dataset, int64_t row0, int64_t count,
                                 const double *data)
{
    if (count < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: negative row count", s->path);
    store_quiet q = store_quiet_begin();
    int rc = result_rows(ctx, s, name, dataset, row0, count, (double *)data, 1);
    store_quiet_end(q);
    return rc;
}

int elsa_store_result_write(elsa_context *ctx, elsa_store *s, const char *name,
                            const char *dataset, int rank, const int64_t *dims,
                            const double *data)
{
    store_quiet q = store_quiet_begin();
    int rc = result_create(ctx, s, name, dataset, rank, dims);
    if (!rc)
        rc = result_rows(ctx, s, name, dataset, 0, -1, (double *)data, 1);
    store_quiet_end(q);
    return rc;
}

int elsa_store_result_dims(elsa_context *ctx, const elsa_store *s, const char *name,
                           const char *dataset, int *rank, int64_t *dims)
{
    store_quiet q = store_quiet_begin();
    char path[2 * ELSA_STORE_STRING_MAX + 16];
    hsize_t hd[ELSA_STORE_MAX_RANK];
    int r = 0;
    hid_t d = result_open(ctx, s, name, dataset, path, sizeof path, &r, hd);
    int rc = d < 0 ? elsa_context_status(ctx) : ELSA_OK;
    if (d >= 0) {
        *rank = r;
        for (int i = 0; i < r; i++)
            dims[i] = (int64_t)hd[i];
        H5Dclose(d);
    }
    store_quiet_end(q);
    return rc;
}

int elsa_store_result_read(elsa_context *ctx, const elsa_store *s, const char *name,
                           const char *dataset, double *data, int64_t capacity)
{
    int rank = 0;
    int64_t dims[ELSA_STORE_MAX_RANK];
    int rc = elsa_store_result_dims(ctx, s, name, dataset, &rank, dims);
    if (rc)
        return rc;
    int64_t total = 1;
    for (int i = 0; i < rank; i++)
        total *= dims[i];
    if (total > capacity)
        return elsa_error(ctx, ELSA_EUSAGE,
                          "%s: /results/%s/%s has %lld values, the buffer holds %lld", s->path,
                          name, dataset, (long long)total, (long long)capacity);
    store_quiet q = store_quiet_begin();
    rc = result_rows(ctx, s, name, dataset, 0, -1, data, 0);
    store_quiet_end(q);
    return rc;
}

int elsa_store_result_read_rows(elsa_context *ctx, const elsa_store *s, const char *name,
                                const char *dataset, int64_t row0, int64_t count, double *data)
{
    if (count < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: negative row count", s->path);
    store_quiet q = store_quiet_begin();
    int rc = result_rows(ctx, s, name, dataset, row0, count, data, 0);
    store_quiet_end(q);
    return rc;
}
