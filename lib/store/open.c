/* elsa store: opening and validating a store. */
#include "store/store_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Reads a string attribute of obj (fixed or variable length) into buf;
 * returns 1 when present and a string, 0 when absent, -1 when unreadable,
 * -2 when not a string. */
int store_read_string_attr(hid_t obj, const char *key, char *buf, size_t size)
{
    if (H5Aexists(obj, key) <= 0)
        return 0;
    hid_t a = H5Aopen(obj, key, H5P_DEFAULT);
    if (a < 0)
        return -1;
    hid_t ft = H5Aget_type(a);
    int rc = -1;
    if (ft >= 0 && H5Tget_class(ft) != H5T_STRING)
        rc = -2;
    else if (ft >= 0 && H5Tis_variable_str(ft) > 0) {
        hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, H5T_VARIABLE);
        char *v = NULL;
        if (H5Aread(a, mt, &v) >= 0 && v) {
            snprintf(buf, size, "%s", v);
            H5free_memory(v);
            rc = 1;
        }
        H5Tclose(mt);
    } else if (ft >= 0) {
        size_t n = H5Tget_size(ft);
        char *v = calloc(n + 1, 1);
        hid_t mt = store_string_type(n + 1);
        if (v && H5Aread(a, mt, v) >= 0) {
            snprintf(buf, size, "%s", v);
            rc = 1;
        }
        H5Tclose(mt);
        free(v);
    }
    if (ft >= 0)
        H5Tclose(ft);
    H5Aclose(a);
    return rc;
}

hid_t store_open_checked(elsa_context *ctx, const elsa_store *s, const char *name,
                          H5T_class_t cls, int rank, hsize_t *dims, size_t row_bytes)
{
    htri_t ex = H5Lexists(s->file, name, H5P_DEFAULT);
    if (ex <= 0) {
        store_h5_error(ctx, s, ELSA_EINPUT, name,
                       "missing: not a complete elsa store (truncated or damaged?)");
        return -1;
    }
    hid_t dapl = store_dapl(row_bytes);
    hid_t d = H5Dopen2(s->file, name, dapl);
    if (d < 0)
        store_h5_error(ctx, s, ELSA_EINPUT, name, "cannot open (corrupted store?)");
    if (dapl >= 0)
        H5Pclose(dapl);
    if (d < 0)
        return -1;
    int got = 0;
    const char *why = store_dataset_shape(d, cls, rank, rank, &got, dims);
    if (why) {
        H5Dclose(d);
        store_h5_error(ctx, s, ELSA_EINPUT, name, "%s (expected rank %d)", why, rank);
        return -1;
    }
    return d;
}

const char *store_dataset_shape(hid_t d, H5T_class_t cls, int min_rank, int max_rank, int *rank,
                                hsize_t *dims)
{
    hid_t t = H5Dget_type(d);
    hid_t sp = H5Dget_space(d);
    int r = sp < 0 ? -1 : H5Sget_simple_extent_ndims(sp);
    const char *why = NULL;
    if (t < 0 || sp < 0)
        why = "unreadable type or shape";
    else if (H5Tget_class(t) != cls)
        why = cls == H5T_FLOAT ? "not floating point" : cls == H5T_INTEGER ? "not integer"
                                                                            : "not strings";
    else if (cls == H5T_STRING && H5Tis_variable_str(t) != 0)
        why = "variable-length strings (elsa stores fixed-length strings)";
    else if (cls == H5T_STRING && H5Tget_size(t) > ELSA_STORE_SOURCE_MAX)
        why = "strings too wide";
    else if (r < min_rank || r > max_rank)
        why = "wrong rank";
    if (!why) {
        H5Sget_simple_extent_dims(sp, dims, NULL);
        *rank = r;
    }
    if (t >= 0)
        H5Tclose(t);
    if (sp >= 0)
        H5Sclose(sp);
    return why;
}

static int read_topology(elsa_context *ctx, elsa_store *s, int32_t V)
{
    hsize_t fd[2], ed[2];
    hid_t df = store_open_checked(ctx, s, "/topology/faces", H5T_INTEGER, 2, fd, 12);
    if (df < 0)
        return elsa_context_status(ctx);
    hid_t de = store_open_checked(ctx, s, "/topology/edges", H5T_INTEGER, 2, ed, 8);
    if (de < 0) {
        H5Dclose(df);
        return elsa_context_status(ctx);
    }
    int rc = ELSA_OK;
    int32_t *faces = NULL, *edges = NULL;
    if (fd[1] != 3 || fd[0] < 1 || fd[0] > INT32_MAX / 3)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /topology/faces: shape [%llu,%llu] is not [F,3]",
                        s->path, (unsigned long long)fd[0], (unsigned long long)fd[1]);
    else if (ed[1] != 2 || ed[0] < 1 || ed[0] > INT32_MAX / 2)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /topology/edges: shape [%llu,%llu] is not [E,2]",
                        s->path, (unsigned long long)ed[0], (unsigned long long)ed[1]);
    if (!rc && (hsize_t)V > 3 * fd[0])
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/positions: %d vertices, more than the "
                        "%llu faces of /topology/faces can use (corrupted?)", s->path, V,
                        (unsigned long long)fd[0]);
    if (!rc)
        rc = store_check_written(ctx, s, df, "/topology/faces");
    if (!rc)
        rc = store_check_written(ctx, s, de, "/topology/edges");
    if (!rc) {
        faces = elsa_malloc(ctx, 3 * (size_t)fd[0], sizeof *faces);
        edges = elsa_malloc(ctx, 2 * (size_t)ed[0], sizeof *edges);
        if (!faces || !edges)
            rc = ELSA_ENOMEM;
    }
    if (!rc && H5Dread(df, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, faces) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, "/topology/faces", "cannot read (corrupted?)");
    if (!rc && H5Dread(de, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, "/topology/edges", "cannot read (corrupted?)");
    if (!rc) {
        rc = elsa_topology_alloc(ctx, V, (int32_t)fd[0], faces, &s->topo);
        if (rc)
            elsa_error_prefix(ctx, "%s: /topology/faces: not a valid topology: ", s->path);
    }
    if (!rc && (hsize_t)s->topo->E != ed[0])
        rc = elsa_error(ctx, ELSA_EINPUT,
                        "%s: /topology/edges: %llu edges, but the faces have %d (corrupted?)",
                        s->path, (unsigned long long)ed[0], s->topo->E);
    if (!rc && memcmp(edges, s->topo->edges, 2 * sizeof(int32_t) * ed[0]) != 0)
        rc = elsa_error(ctx, ELSA_EINPUT,
                        "%s: /topology/edges: differ from the edges of /topology/faces "
                        "(corrupted?)",
                        s->path);
    elsa_free(faces);
    elsa_free(edges);
    H5Dclose(df);
    H5Dclose(de);
    return rc;
}

/* A dataset claims dims (its extent); the chunks HDF5 allocated say how
 * much was written.  Refuses (ELSA_EINPUT, naming the dataset) a dataset
 * whose extent needs more chunks than the file could hold (each chunk at
 * least its 4-byte checksum) or than were written: a store is only ever
 * extended by writing its rows, so an extent beyond the written chunks is
 * a damaged or crafted file, and reading it would return fill values (or,
 * for 1e12 rows, spin and run out of memory). */
int store_check_written(elsa_context *ctx, const elsa_store *s, hid_t d, const char *name)
{
    hid_t sp = H5Dget_space(d), dcpl = H5Dget_create_plist(d);
    hsize_t dims[8], chunk[8];
    int rank = sp >= 0 ? H5Sget_simple_extent_dims(sp, dims, NULL) : -1;
    int ok = rank >= 0 && rank <= 8 && dcpl >= 0;
    int chunked = ok && H5Pget_layout(dcpl) == H5D_CHUNKED;
    if (chunked && H5Pget_chunk(dcpl, rank, chunk) != rank)
        ok = 0;
    if (sp >= 0)
        H5Sclose(sp);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (!ok)
        return store_h5_error(ctx, s, ELSA_EINPUT, name, "unreadable shape or layout "
                              "(corrupted store?)");
    double need = 1, elems = 1;
    for (int i = 0; i < rank; i++) {
        elems *= (double)dims[i];
        if (chunked)
            need *= chunk[i] ? ceil((double)dims[i] / (double)chunk[i]) : INFINITY;
    }
    if (elems == 0)
        return ELSA_OK;
    struct stat st;
    double room = stat(s->tmp_path ? s->tmp_path : s->path, &st) == 0 ? (double)st.st_size : 0;
    if (!chunked) { /* a contiguous dataset: its bytes must fit in the file */
        if (elems > room)
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s: claims %.0f values, more than the "
                              "file of %.0f bytes holds (corrupted store?)", s->path, name,
                              elems, room);
        return ELSA_OK;
    }
    if (4 * need > room)
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: claims %llu rows, more than the file of "
                          "%.0f bytes can hold (corrupted store?)", s->path, name,
                          (unsigned long long)dims[0], room);
    hsize_t written = 0;
    hid_t all = H5Dget_space(d); /* every element selected */
    herr_t counted = all < 0 ? -1 : H5Dget_num_chunks(d, all, &written);
    if (all >= 0)
        H5Sclose(all);
    if (counted < 0)
        return store_h5_error(ctx, s, ELSA_EINPUT, name, "cannot count its chunks "
                              "(corrupted store?)");
    if ((double)written < need)
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: claims %llu rows, but only %.0f of its "
                          "%.0f chunks were written (corrupted store?)", s->path, name,
                          (unsigned long long)dims[0], (double)written, need);
    return ELSA_OK;
}

/* A text that names, labels or keys may hold: valid UTF-8 (no overlong
 * forms, no surrogates, nothing above U+10FFFF).  With names != 0 also no
 * control characters (U+0000..U+001F, U+007F). */
int store_text_ok(const char *text, int names)
{
    const unsigned char *p = (const unsigned char *)text;
    while (*p) {
        unsigned c = *p;
        if (c < 0x80) {
            if (names && (c < 0x20 || c == 0x7f))
                return 0;
            p++;
            continue;
        }
        int n = c >= 0xf0 ? 3 : c >= 0xe0 ? 2 : c >= 0xc2 ? 1 : -1;
        if (n < 0 || c > 0xf4)
            return 0;
        unsigned cp = c & (0x3fu >> n);
        for (int i = 1; i <= n; i++) {
            if ((p[i] & 0xc0) != 0x80)
                return 0;
            cp = (cp << 6) | (p[i] & 0x3fu);
        }
        if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
            (cp >= 0xd800 && cp <= 0xdfff))
            return 0;
        p += n + 1;
    }
    return 1;
}

int elsa_store_text_valid(const char *text, int name)
{
    size_t n = strlen(text);
    return n < ELSA_STORE_STRING_MAX && (!name || n > 0) && store_text_ok(text, name);
}

/* Reads every row name once: each must be non-empty UTF-8 without control
 * characters, and unique (the name index is kept). */
static int check_name(elsa_context *ctx, const elsa_store *s, char *name, int64_t row, void *arg)
{
    store_names *nm = arg;
    int64_t prev = store_names_find(nm, name);
    if (!name[0])
        return elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/names: row %lld has an empty "
                          "name (corrupted store?)", s->path, (long long)row);
    if (!store_text_ok(name, 1))
        return elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/names: the name of row %lld is "
                          "not UTF-8 text without control characters (corrupted "
                          "store?)", s->path, (long long)row);
    if (prev >= 0)
        return elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/names: rows %lld and %lld are "
                          "both named '%s' (corrupted store?)", s->path, (long long)prev,
                          (long long)row, name);
    return store_names_add(ctx, nm, name, row);
}

static int validate_names(elsa_context *ctx, elsa_store *s)
{
    store_names *nm = &s->cache->names;
    int rc = store_texts_each(ctx, s, s->d_names, "/shapes/names", check_name, nm);
    if (rc)
        store_names_clear(nm);
    else
        nm->loaded = 1;
    return rc;
}

/* Reads every value of the label dataset d (path) once: each must be
 * UTF-8. */
/* A label value: UTF-8 (arg: the dataset's path). */
static int check_label(elsa_context *ctx, const elsa_store *s, char *v, int64_t row, void *arg)
{
    if (store_text_ok(v, 0))
        return ELSA_OK;
    return elsa_error(ctx, ELSA_EINPUT, "%s: %s: the label of row %lld is not UTF-8 "
                      "(corrupted store?)", s->path, (const char *)arg, (long long)row);
}

static int validate_label(elsa_context *ctx, const elsa_store *s, hid_t d, const char *path)
{
    return store_texts_each(ctx, s, d, path, check_label, (void *)path);
}

/* The root's format and format_version attributes: an elsa store of a
 * version this elsa reads (into s->version). */
static int validate_format(elsa_context *ctx, elsa_store *s)
{
    char text[256];
    hid_t root = H5Gopen2(s->file, "/", H5P_DEFAULT);
    if (root < 0)
        return store_h5_error(ctx, s, ELSA_EINPUT, NULL,
                              "cannot open the root group (corrupted store?)");
    int r = store_read_string_attr(root, "format", text, sizeof text);
    if (r <= 0) {
        H5Gclose(root);
        if (r == 0)
            return elsa_error(ctx, ELSA_EINPUT,
                              "%s: an HDF5 file, but not an elsa shape-space store (no 'format' "
                              "attribute on /); stores are made by 'elsa import'",
                              s->path);
        return store_h5_error(ctx, s, ELSA_EINPUT, "/", "unreadable 'format' attribute");
    }
    if (strcmp(text, ELSA_STORE_FORMAT) != 0) {
        H5Gclose(root);
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: an HDF5 file, but not an elsa shape-space store (format is "
                          "'%.100s', not '" ELSA_STORE_FORMAT "')",
                          s->path, text);
    }
    long long version = -1;
    if (H5Aexists(root, "format_version") > 0) {
        hid_t a = H5Aopen(root, "format_version", H5P_DEFAULT);
        hid_t t = a >= 0 ? H5Aget_type(a) : -1;
        if (t >= 0 && H5Tget_class(t) == H5T_INTEGER)
            if (H5Aread(a, H5T_NATIVE_LLONG, &version) < 0)
                version = -1;
        if (t >= 0)
            H5Tclose(t);
        if (a >= 0)
            H5Aclose(a);
    }
    H5Gclose(root);
    if (version < 0)
        return store_h5_error(ctx, s, ELSA_EINPUT, "/",
                              "missing or unreadable integer 'format_version' (corrupted?)");
    if (version > ELSA_STORE_FORMAT_VERSION)
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: store format version %lld is newer than this elsa %s reads "
                          "(version %d); upgrade elsa to read it",
                          s->path, version, elsa_version(), ELSA_STORE_FORMAT_VERSION);
    if (version < 1)
        return elsa_error(ctx, ELSA_EINPUT, "%s: store format version %lld is not valid",
                          s->path, version);
    s->version = (int)version;
    return ELSA_OK;
}

/* The topology and the row datasets, open in s, of the shapes of N, V and
 * E; every one written whole. */
static int validate_rows(elsa_context *ctx, elsa_store *s)
{
    hsize_t dn[1], dl[2], db[2], dp[3], di[1];
    s->d_positions = store_open_checked(ctx, s, "/shapes/positions", H5T_FLOAT, 3, dp, 0);
    if (s->d_positions < 0)
        return elsa_context_status(ctx);
    if (dp[2] != 3 || dp[1] < 3 || dp[1] > INT32_MAX / 3)
        return elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/positions: shape is not [N,V,3]",
                          s->path);
    s->V = (int32_t)dp[1];
    s->N = (int64_t)dp[0];
    int rc = read_topology(ctx, s, s->V);
    if (rc)
        return rc;
    size_t rowb = 8 * (size_t)s->topo->E;
    /* reopen positions with a cache sized for its rows */
    H5Dclose(s->d_positions);
    s->d_positions = store_open_checked(ctx, s, "/shapes/positions", H5T_FLOAT, 3, dp, 24 * dp[1]);
    s->d_lengths = store_open_checked(ctx, s, "/shapes/lengths", H5T_FLOAT, 2, dl, rowb);
    s->d_bending = s->d_lengths < 0 ? -1
                                    : store_open_checked(ctx, s, "/shapes/bending", H5T_FLOAT, 2,
                                                         db, rowb);
    s->d_names = s->d_bending < 0 ? -1
                                  : store_open_checked(ctx, s, "/shapes/names", H5T_STRING, 1, dn,
                                                       ELSA_STORE_STRING_MAX * 64);
    s->d_inputs = s->d_names < 0 ? -1
                                 : store_open_checked(ctx, s, "/provenance/inputs", H5T_STRING, 1,
                                                      di, ELSA_STORE_SOURCE_MAX * 16);
    if (s->d_positions < 0 || s->d_inputs < 0)
        return elsa_context_status(ctx);
    const char *bad = NULL;
    if (dl[0] != dp[0] || dl[1] != (hsize_t)s->topo->E)
        bad = "/shapes/lengths";
    else if (db[0] != dp[0] || db[1] != (hsize_t)s->topo->E)
        bad = "/shapes/bending";
    else if (dn[0] != dp[0])
        bad = "/shapes/names";
    else if (di[0] != dp[0])
        bad = "/provenance/inputs";
    if (bad)
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: %s: shape disagrees with N = %lld, V = %d, E = %d of the store "
                          "(corrupted?)",
                          s->path, bad, (long long)s->N, s->V, s->topo->E);
    hid_t ds[] = {s->d_names, s->d_inputs, s->d_lengths, s->d_bending, s->d_positions};
    const char *names[] = {"/shapes/names", "/provenance/inputs", "/shapes/lengths",
                           "/shapes/bending", "/shapes/positions"};
    for (int i = 0; i < 5; i++) {
        rc = store_check_written(ctx, s, ds[i], names[i]);
        if (rc)
            return rc;
    }
    return ELSA_OK;
}

/* Every label: N rows of valid text under a UTF-8 key, written whole. */
static int validate_labels(elsa_context *ctx, const elsa_store *s)
{
    int64_t nk = 0;
    int rc = elsa_store_child_count(ctx, s, "/shapes/labels", &nk);
    for (int64_t k = 0; k < nk && !rc; k++) {
        char key[ELSA_STORE_STRING_MAX], path[ELSA_STORE_STRING_MAX + 32];
        rc = elsa_store_child_name(ctx, s, "/shapes/labels", k, key, sizeof key);
        if (rc)
            break;
        snprintf(path, sizeof path, "/shapes/labels/%s", key);
        hsize_t dk[1];
        hid_t d = store_open_checked(ctx, s, path, H5T_STRING, 1, dk, 0);
        if (d < 0)
            return elsa_context_status(ctx);
        if (dk[0] != (hsize_t)s->N)
            rc = elsa_error(ctx, ELSA_EINPUT,
                            "%s: %s: %llu rows, the store has %lld (corrupted?)", s->path, path,
                            (unsigned long long)dk[0], (long long)s->N);
        if (!rc && !store_text_ok(key, 0))
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: a label key is not UTF-8 (corrupted store?)",
                            s->path);
        if (!rc)
            rc = store_check_written(ctx, s, d, path);
        if (!rc)
            rc = validate_label(ctx, s, d, path);
        H5Dclose(d);
    }
    return rc;
}

static int validate(elsa_context *ctx, elsa_store *s)
{
    int rc = validate_format(ctx, s);
    if (!rc)
        rc = validate_rows(ctx, s);
    if (rc)
        return rc;
    const char *groups[] = {"/shapes/labels", "/results", "/provenance"};
    for (int i = 0; i < 3; i++)
        if (elsa_store_path_kind(s, groups[i]) == 2)
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s is a dataset, not a group "
                              "(corrupted store?)", s->path, groups[i]);
    rc = validate_names(ctx, s);
    if (!rc)
        rc = validate_labels(ctx, s);
    return rc;
}

static int store_open(elsa_context *ctx, const char *path, elsa_store_mode mode,
                      const elsa_store_options *opts, elsa_store **out)
{
    if (mode != ELSA_STORE_READ && mode != ELSA_STORE_UPDATE)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: unknown open mode %d", path, (int)mode);
    struct stat st;
    if (stat(path, &st) != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (S_ISDIR(st.st_mode))
        return elsa_error(ctx, ELSA_EINPUT, "%s: is a folder, not a store", path);
    if (access(path, R_OK) != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (!elsa_store_probe(path))
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: not an HDF5 file (no HDF5 signature), so not an elsa store; "
                          "stores are made by 'elsa import'",
                          path);
    elsa_store_options o = opts ? *opts : elsa_store_options_default();
    int rc = store_check_options(ctx, &o);
    if (rc)
        return rc;
    elsa_store *s = store_new(ctx, path);
    if (!s)
        return ELSA_ENOMEM;
    s->opts = o;
    const char *h5path = path;
    if (mode == ELSA_STORE_UPDATE) {
        s->writable = 1;
        rc = store_lock_original(ctx, path, &s->lock_fd);
        if (!rc)
            rc = store_temp_create(ctx, s, path, &s->tmp_path);
        if (!rc)
            rc = store_copy_to(ctx, path, s->lock_fd, s->tmp_path);
        h5path = s->tmp_path;
    }
    if (!rc) {
        hid_t fapl = store_file_access();
        s->file = H5Fopen(h5path, s->writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl);
        if (s->file < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, NULL,
                                "an HDF5 signature, but HDF5 cannot open it: truncated or "
                                "corrupted file");
        if (fapl >= 0)
            H5Pclose(fapl);
    }
    if (!rc)
        rc = validate(ctx, s);
    if (!rc)
        rc = store_source_read(ctx, s);
    if (!rc && s->writable) {
        s->work = elsa_malloc(ctx, 2 * (size_t)s->topo->E, sizeof(double));
        if (!s->work)
            rc = ELSA_ENOMEM;
    }
    if (rc) {
        store_destroy(s, 1);
        return rc;
    }
    s->N0 = s->N;
    if (s->writable) {
        for (int k = 1; k < 100000; k++) {
            snprintf(s->prov_path, sizeof s->prov_path, "/provenance/update_%03d", k);
            if (elsa_store_path_kind(s, s->prov_path) == 0)
                break;
        }
    }
    *out = s;
    return ELSA_OK;
}

int elsa_store_open(elsa_context *ctx, const char *path, elsa_store_mode mode,
                    const elsa_store_options *opts, elsa_store **out)
{
    store_quiet q = store_quiet_begin();
    int rc = store_open(ctx, path, mode, opts, out);
    store_quiet_end(q);
    return rc;
}
