/* elsa store: creating a store. */
#include "store/store_internal.h"

#include <math.h>
#include <stdio.h>
#include <sys/stat.h>

static hid_t make_group(elsa_context *ctx, const elsa_store *s, const char *name)
{
    hid_t g = H5Gcreate2(s->file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
        store_h5_error(ctx, s, ELSA_EIO, name, "cannot create group");
    return g;
}

/* An int32 dataset [rows, cols], or [rows] when cols is 0. */
int store_write_ints(elsa_context *ctx, const elsa_store *s, const char *name,
                     const int32_t *data, hsize_t rows, hsize_t cols, const char *desc)
{
    const int rank = cols ? 2 : 1;
    const hsize_t width = cols ? cols : 1;
    hsize_t dims[2] = {rows, cols};
    hsize_t chunk[2] = {rows, cols};
    if (chunk[0] * width * 4 > 65536)
        chunk[0] = 65536 / (width * 4);
    if (chunk[0] < 1)
        chunk[0] = 1;
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t p = store_dcpl(s, rank, chunk, s->opts.deflate > 0 ? s->opts.deflate : 1,
                         H5T_STD_I32LE, NULL);
    hid_t d = sp < 0 || p < 0 ? -1
                              : H5Dcreate2(s->file, name, H5T_STD_I32LE, sp, H5P_DEFAULT, p,
                                           H5P_DEFAULT);
    int rc = ELSA_OK;
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, name, "cannot write");
    if (rc == ELSA_OK)
        rc = store_attr_string(ctx, s, d, name, "description", desc);
    if (d >= 0)
        H5Dclose(d);
    if (p >= 0)
        H5Pclose(p);
    if (sp >= 0)
        H5Sclose(sp);
    return rc;
}

/* An extendible dataset with rows of shape inner (rank - 1 dims), 0 rows. */
static hid_t make_rows_dataset(elsa_context *ctx, const elsa_store *s, const char *name, int rank,
                               const hsize_t *inner, hid_t type, hsize_t chunk_rows,
                               const void *fill, int level, const char *desc)
{
    hsize_t dims[3] = {0, 0, 0}, maxdims[3] = {H5S_UNLIMITED, 0, 0}, chunk[3] = {chunk_rows, 0, 0};
    size_t row_bytes = H5Tget_size(type);
    for (int i = 1; i < rank; i++) {
        dims[i] = maxdims[i] = chunk[i] = inner[i - 1];
        row_bytes *= (size_t)inner[i - 1];
    }
    hid_t sp = H5Screate_simple(rank, dims, maxdims);
    hid_t p = store_dcpl(s, rank, chunk, level, type, fill);
    hid_t a = store_dapl(row_bytes * (size_t)chunk_rows);
    hid_t d = sp < 0 || p < 0 || a < 0 ? -1
                                       : H5Dcreate2(s->file, name, type, sp, H5P_DEFAULT, p, a);
    if (d < 0)
        store_h5_error(ctx, s, ELSA_EIO, name, "cannot create dataset");
    else if (store_attr_string(ctx, s, d, name, "description", desc)) {
        H5Dclose(d);
        d = -1;
    }
    if (a >= 0)
        H5Pclose(a);
    if (p >= 0)
        H5Pclose(p);
    if (sp >= 0)
        H5Sclose(sp);
    return d;
}

static int create_layout(elsa_context *ctx, elsa_store *s)
{
    const elsa_topology *t = s->topo;
    hid_t root = H5Gopen2(s->file, "/", H5P_DEFAULT);
    if (root < 0)
        return store_h5_error(ctx, s, ELSA_EIO, "/", "cannot open");
    int rc = store_attr_string(ctx, s, root, "/", "format", ELSA_STORE_FORMAT);
    if (!rc)
        rc = store_attr_int64(ctx, s, root, "/", "format_version", ELSA_STORE_FORMAT_VERSION);
    if (!rc)
        rc = store_attr_string(ctx, s, root, "/", "elsa_version", elsa_version());
    H5Gclose(root);
    const char *groups[] = {"/topology", "/shapes", "/shapes/labels", "/provenance", "/results"};
    for (size_t i = 0; i < sizeof groups / sizeof *groups && !rc; i++) {
        hid_t g = make_group(ctx, s, groups[i]);
        if (g < 0)
            rc = elsa_context_status(ctx);
        else
            H5Gclose(g);
    }
    if (!rc)
        rc = store_write_ints(ctx, s, "/topology/faces", t->faces, (hsize_t)t->F, 3,
                              "F x 3 vertex ids of each triangle, counter-clockwise from outside");
    if (!rc)
        rc = store_write_ints(ctx, s, "/topology/edges", t->edges, (hsize_t)t->E, 2,
                              "E x 2: edge k = (a, b), a < b, sorted by (a, b); the column "
                              "order of /shapes/lengths and /shapes/bending");
    if (rc)
        return rc;
    double nan = NAN;
    hsize_t cr = (hsize_t)s->opts.chunk_rows;
    hsize_t e = (hsize_t)t->E, v3[2] = {(hsize_t)t->V, 3};
    s->d_lengths = make_rows_dataset(ctx, s, "/shapes/lengths", 2, &e, H5T_IEEE_F64LE, cr, &nan,
                                     -1, "N x E edge lengths, row-major, edge order of "
                                         "/topology/edges");
    if (s->d_lengths < 0)
        return elsa_context_status(ctx);
    s->d_bending = make_rows_dataset(ctx, s, "/shapes/bending", 2, &e, H5T_IEEE_F64LE, cr, &nan,
                                     -1, "N x E bending angles in (-pi, pi] (DESIGN.md 1), NaN on "
                                         "boundary edges");
    if (s->d_bending < 0)
        return elsa_context_status(ctx);
    s->d_positions = make_rows_dataset(ctx, s, "/shapes/positions", 3, v3, H5T_IEEE_F64LE, cr,
                                       &nan, -1, "N x V x 3 vertex positions as imported");
    if (s->d_positions < 0)
        return elsa_context_status(ctx);
    hid_t st = store_string_type(ELSA_STORE_STRING_MAX);
    hid_t sr = store_string_type(ELSA_STORE_SOURCE_MAX);
    s->d_names = make_rows_dataset(ctx, s, "/shapes/names", 1, NULL, st, 64, NULL,
                                   s->opts.deflate > 0 ? s->opts.deflate : 1,
                                   "N unique row names");
    if (s->d_names >= 0)
        s->d_inputs = make_rows_dataset(ctx, s, "/provenance/inputs", 1, NULL, sr, 16, NULL,
                                        s->opts.deflate > 0 ? s->opts.deflate : 1,
                                        "N: the source (file) of every row");
    H5Tclose(st);
    H5Tclose(sr);
    if (s->d_names < 0 || s->d_inputs < 0)
        return elsa_context_status(ctx);
    return ELSA_OK;
}

int store_check_options(elsa_context *ctx, const elsa_store_options *o)
{
    if (o->deflate < 0 || o->deflate > 9)
        return elsa_error(ctx, ELSA_EUSAGE, "deflate level %d is not in 0..9", o->deflate);
    if (o->chunk_rows < 1 || o->chunk_rows > 4096)
        return elsa_error(ctx, ELSA_EUSAGE, "chunk_rows %d is not in 1..4096", o->chunk_rows);
    return ELSA_OK;
}

static int store_create(elsa_context *ctx, const char *path, const elsa_topology *t,
                        const elsa_store_options *opts, elsa_store **out)
{
    elsa_store_options o = opts ? *opts : elsa_store_options_default();
    int rc = store_check_options(ctx, &o);
    if (rc)
        return rc;
    if (!t || t->E < 1 || t->F < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: a store needs a topology with faces", path);
    struct stat st;
    if (!o.overwrite && stat(path, &st) == 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s exists; not replacing it", path);
    elsa_store *s = store_new(ctx, path);
    if (!s)
        return ELSA_ENOMEM;
    s->opts = o;
    s->writable = s->creating = 1;
    s->version = ELSA_STORE_FORMAT_VERSION;
    snprintf(s->prov_path, sizeof s->prov_path, "/provenance");
    s->prov_made = 1;
    rc = elsa_topology_alloc(ctx, t->V, t->F, t->faces, &s->topo);
    if (!rc) {
        s->V = t->V;
        s->work = elsa_malloc(ctx, 2 * (size_t)t->E, sizeof(double));
        if (!s->work)
            rc = ELSA_ENOMEM;
    }
    if (!rc)
        rc = store_temp_create(ctx, s, path, &s->tmp_path);
    if (rc) {
        store_destroy(s, 1);
        return rc;
    }
    hid_t fapl = store_file_access();
    s->file = H5Fcreate(s->tmp_path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (s->file < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, NULL, "cannot create the HDF5 file '%s'",
                            s->tmp_path);
    if (fapl >= 0)
        H5Pclose(fapl);
    if (!rc)
        rc = create_layout(ctx, s);
    if (rc) {
        store_destroy(s, 1);
        return rc;
    }
    *out = s;
    return ELSA_OK;
}

int elsa_store_create(elsa_context *ctx, const char *path, const elsa_topology *t,
                      const elsa_store_options *opts, elsa_store **out)
{
    store_quiet q = store_quiet_begin();
    int rc = store_create(ctx, path, t, opts, out);
    store_quiet_end(q);
    return rc;
}
