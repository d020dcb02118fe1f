/* elsa store: helpers shared by the module, options, the handle's life
 * cycle and sizes.  The atomicity design is described in store.h. */
#include "store/store_internal.h"

#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- small helpers shared by the module ---------------------------------- */

typedef struct h5_walk {
    char desc[256];
    int found;
} h5_walk;

static herr_t h5_walk_cb(unsigned n, const H5E_error2_t *err, void *data)
{
    h5_walk *w = data;
    if (!w->found && err->desc && *err->desc) {
        /* a failed system call comes as "file write failed: time = ...\n,
         * filename = ..., errno = 28, error message = '...', ...": keep its
         * head and the system's message, on one line */
        const char *d = err->desc, *em = strstr(d, "error message = '");
        const char *end = em ? strchr(em + 17, '\'') : NULL;
        const char *head = em ? strpbrk(d, ":,") : NULL; /* "file write failed:", "... properly," */
        if (em && end && head && head < em)
            snprintf(w->desc, sizeof w->desc, "%.*s: %.*s", (int)(head - d), d,
                     (int)(end - em - 17), em + 17);
        else
            snprintf(w->desc, sizeof w->desc, "%s", d);
        for (char *c = w->desc; *c; c++)
            if (*c == '\n' || *c == '\r')
                *c = ' ';
        w->found = 1;
    }
    (void)n;
    return 0;
}

int store_h5_error(elsa_context *ctx, const elsa_store *s, int status, const char *object,
                   const char *fmt, ...)
{
    char what[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    h5_walk w = {{0}, 0};
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk_cb, &w);
    H5Eclear2(H5E_DEFAULT);
    const char *file = s && s->path ? s->path : "store";
    if (w.found)
        return elsa_error(ctx, status, "%s: %s%s%s (HDF5: %s)", file, object ? object : "",
                          object ? ": " : "", what, w.desc);
    return elsa_error(ctx, status, "%s: %s%s%s", file, object ? object : "", object ? ": " : "",
                      what);
}

hid_t store_string_type(size_t size)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0)
        return t;
    H5Tset_size(t, size);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
}

hid_t store_dcpl(const elsa_store *s, int rank, const hsize_t *chunk, int level, hid_t type,
                 const void *fill)
{
    hid_t p = H5Pcreate(H5P_DATASET_CREATE);
    if (p < 0)
        return p;
    if (level < 0)
        level = s->opts.deflate;
    /* shuffle only helps deflate; the checksum is always on */
    if (H5Pset_chunk(p, rank, chunk) < 0 || (level > 0 && H5Pset_shuffle(p) < 0) ||
        (level > 0 && H5Pset_deflate(p, (unsigned)level) < 0) || H5Pset_fletcher32(p) < 0 ||
        (fill && H5Pset_fill_value(p, type, fill) < 0) ||
        H5Pset_fill_time(p, H5D_FILL_TIME_IFSET) < 0) {
        H5Pclose(p);
        return -1;
    }
    return p;
}

hid_t store_dapl(size_t chunk_bytes)
{
    hid_t p = H5Pcreate(H5P_DATASET_ACCESS);
    if (p < 0)
        return p;
    size_t bytes = 4 * chunk_bytes;
    if (bytes < ((size_t)1 << 20))
        bytes = (size_t)1 << 20;
    H5Pset_chunk_cache(p, 521, bytes, 1.0);
    return p;
}

static int attr_write(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, hid_t type, const void *value)
{
    if (H5Aexists(obj, key) > 0 && H5Adelete(obj, key) < 0)
        return store_h5_error(ctx, s, ELSA_EIO, objname, "cannot replace attribute '%s'", key);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = sp < 0 ? -1 : H5Acreate2(obj, key, type, sp, H5P_DEFAULT, H5P_DEFAULT);
    int rc = ELSA_OK;
    if (a < 0 || H5Awrite(a, type, value) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, objname, "cannot write attribute '%s'", key);
    if (a >= 0)
        H5Aclose(a);
    if (sp >= 0)
        H5Sclose(sp);
    return rc;
}

int store_attr_string(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, const char *value)
{
    size_t n = strlen(value);
    if (n > 60000)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: %s: attribute '%s' is %zu bytes, more than 60000",
                          s->path, objname, key, n);
    hid_t t = store_string_type(n + 1);
    if (t < 0)
        return store_h5_error(ctx, s, ELSA_EIO, objname, "cannot make a string type");
    int rc = attr_write(ctx, s, obj, objname, key, t, value);
    H5Tclose(t);
    return rc;
}

int store_attr_int64(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                     const char *key, int64_t value)
{
    return attr_write(ctx, s, obj, objname, key, H5T_NATIVE_INT64, &value);
}

int store_attr_double(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, double value)
{
    return attr_write(ctx, s, obj, objname, key, H5T_NATIVE_DOUBLE, &value);
}

int store_check_component(elsa_context *ctx, const char *what, const char *name)
{
    if (!name || !*name)
        return elsa_error(ctx, ELSA_EUSAGE, "%s is empty", what);
    if (strchr(name, '/') || !strcmp(name, ".") || !strcmp(name, ".."))
        return elsa_error(ctx, ELSA_EUSAGE, "%s '%s' contains '/' or is '.' or '..'", what, name);
    if (strlen(name) >= ELSA_STORE_STRING_MAX)
        return elsa_error(ctx, ELSA_EUSAGE, "%s '%.40s...' is longer than %d bytes", what, name,
                          ELSA_STORE_STRING_MAX - 1);
    return ELSA_OK;
}

int store_write_string(elsa_context *ctx, const elsa_store *s, hid_t d, const char *dname,
                       size_t width, int64_t row, const char *value)
{
    char buf[ELSA_STORE_SOURCE_MAX];
    if (width > sizeof buf)
        return elsa_error(ctx, ELSA_EUSAGE, "string width %zu too large", width);
    memset(buf, 0, width);
    size_t n = strlen(value);
    if (n >= width)
        n = width - 1; /* callers check names; sources are cut */
    memcpy(buf, value, n);
    hid_t t = store_string_type(width);
    hid_t fs = H5Dget_space(d);
    hsize_t start = (hsize_t)row, count = 1;
    hid_t ms = H5Screate_simple(1, &count, NULL);
    int rc = ELSA_OK;
    if (t < 0 || fs < 0 || ms < 0 ||
        H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
        H5Dwrite(d, t, ms, fs, H5P_DEFAULT, buf) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, dname, "cannot write row %lld", (long long)row);
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    if (t >= 0)
        H5Tclose(t);
    return rc;
}

int store_read_string(elsa_context *ctx, const elsa_store *s, hid_t d, const char *dname,
                      size_t width, int64_t row, char *buf, size_t size)
{
    char tmp[ELSA_STORE_SOURCE_MAX];
    if (width > sizeof tmp)
        return elsa_error(ctx, ELSA_EUSAGE, "string width %zu too large", width);
    hid_t t = store_string_type(width);
    hid_t fs = H5Dget_space(d);
    hsize_t start = (hsize_t)row, count = 1;
    hid_t ms = H5Screate_simple(1, &count, NULL);
    int rc = ELSA_OK;
    if (t < 0 || fs < 0 || ms < 0 ||
        H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
        H5Dread(d, t, ms, fs, H5P_DEFAULT, tmp) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, dname,
                            "cannot read row %lld (corrupted store?)", (long long)row);
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    if (t >= 0)
        H5Tclose(t);
    if (rc == ELSA_OK) {
        tmp[width - 1] = '\0';
        if (size > 0)
            snprintf(buf, size, "%s", tmp);
    }
    return rc;
}

/* ---- options, probe -------------------------------------------------------- */

elsa_store_options elsa_store_options_default(void)
{
    /* No compression by default: float64 shape data deflates little, at a
     * cost larger than parsing the meshes; --deflate N turns it on. */
    elsa_store_options o = {0, 1, 0};
    return o;
}

int elsa_store_probe(const char *path)
{
    static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return 0;
    struct stat st;
    int found = 0;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
        for (off_t off = 0; off + 8 <= st.st_size && !found; off = off ? 2 * off : 512) {
            unsigned char b[8];
            if (pread(fd, b, 8, off) != 8)
                break;
            found = memcmp(b, sig, 8) == 0;
        }
    }
    close(fd);
    return found;
}

/* ---- handle life cycle ----------------------------------------------------- */

elsa_store *store_new(elsa_context *ctx, const char *path)
{
    elsa_store *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return NULL;
    s->file = s->d_names = s->d_inputs = s->d_lengths = s->d_bending = s->d_positions = -1;
    s->lock_fd = s->tmp_fd = -1;
    s->opts = elsa_store_options_default();
    s->cache = elsa_malloc(ctx, 1, sizeof *s->cache);
    s->path = elsa_malloc(ctx, strlen(path) + 1, 1);
    if (!s->cache || !s->path) {
        elsa_free(s->cache);
        elsa_free(s->path);
        elsa_free(s);
        return NULL;
    }
    memcpy(s->path, path, strlen(path) + 1);
    return s;
}

void store_close_handles(elsa_store *s)
{
    hid_t *ds[] = {&s->d_names, &s->d_inputs, &s->d_lengths, &s->d_bending, &s->d_positions};
    for (size_t i = 0; i < sizeof ds / sizeof *ds; i++)
        if (*ds[i] >= 0) {
            H5Dclose(*ds[i]);
            *ds[i] = -1;
        }
}

void store_destroy(elsa_store *s, int remove_tmp)
{
    store_close_handles(s);
    if (s->file >= 0)
        H5Fclose(s->file);
    s->file = -1;
    H5Eclear2(H5E_DEFAULT);
    if (s->tmp_path && remove_tmp)
        unlink(s->tmp_path);
    if (s->lock_fd >= 0)
        close(s->lock_fd);
    if (s->tmp_fd >= 0)
        close(s->tmp_fd);
    if (s->cache) {
        store_names_clear(&s->cache->names);
        elsa_free(s->cache->faces.key);
        elsa_free(s->cache->faces.used);
        elsa_free(s->cache);
    }
    elsa_topology_free(&s->topo);
    elsa_manifold_free(&s->source);
    elsa_free(s->work);
    elsa_free(s->tmp_path);
    elsa_free(s->path);
    elsa_free(s);
}

void elsa_store_close(elsa_store **s)
{
    if (!s || !*s)
        return;
    store_quiet q = store_quiet_begin();
    store_destroy(*s, 1);
    store_quiet_end(q);
    *s = NULL;
}

hid_t store_file_access(void)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0)
        H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
    return fapl;
}

/* ---- sizes --------------------------------------------------------------------- */

int64_t elsa_store_N(const elsa_store *s) { return s->N; }
int32_t elsa_store_V(const elsa_store *s) { return s->V; }
int32_t elsa_store_E(const elsa_store *s) { return s->topo->E; }
int32_t elsa_store_F(const elsa_store *s) { return s->topo->F; }
const elsa_topology *elsa_store_topology(const elsa_store *s) { return s->topo; }
const char *elsa_store_path(const elsa_store *s) { return s->path; }
int elsa_store_format_version(const elsa_store *s) { return s->version; }

int64_t elsa_store_row_width(const elsa_store *s, elsa_store_matrix which)
{
    return which == ELSA_STORE_POSITIONS ? 3 * (int64_t)s->V : (int64_t)s->topo->E;
}
