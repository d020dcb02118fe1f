/* elsa store: reading rows and columns. */
#include "store/store_internal.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "mesh/geometry.h"

hid_t store_matrix_dataset(const elsa_store *s, elsa_store_matrix which, const char **name)
{
    switch (which) {
    case ELSA_STORE_LENGTHS: *name = "/shapes/lengths"; return s->d_lengths;
    case ELSA_STORE_BENDING: *name = "/shapes/bending"; return s->d_bending;
    case ELSA_STORE_POSITIONS: *name = "/shapes/positions"; return s->d_positions;
    }
    *name = "?";
    return -1;
}

/* Reads the block [row0, row0+count) x [col0, col0+ncols) of a matrix viewed
 * as N x width. */
static int read_block(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                      int64_t row0, int64_t count, int64_t col0, int64_t ncols, double *out)
{
    const char *name;
    hid_t d = store_matrix_dataset(s, which, &name);
    if (d < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: unknown matrix %d", s->path, (int)which);
    hid_t fs = H5Dget_space(d);
    hsize_t start[3] = {(hsize_t)row0, 0, 0}, cnt[3] = {(hsize_t)count, 0, 0};
    int rank = which == ELSA_STORE_POSITIONS ? 3 : 2;
    if (rank == 2) {
        start[1] = (hsize_t)col0;
        cnt[1] = (hsize_t)ncols;
    } else if (ncols == 3 * (int64_t)s->V) {
        cnt[1] = (hsize_t)s->V;
        cnt[2] = 3;
    } else { /* a single coordinate column */
        start[1] = (hsize_t)(col0 / 3);
        start[2] = (hsize_t)(col0 % 3);
        cnt[1] = cnt[2] = 1;
    }
    /* The memory space has the selection's own shape: with a flat one HDF5 leaves its
     * contiguous fast path and a block of rows reads many times slower. */
    hid_t ms = H5Screate_simple(rank, cnt, NULL);
    int rc = ELSA_OK;
    if (fs < 0 || ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0 ||
        H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, out) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, name,
                            "cannot read rows %lld..%lld (corrupted store?)", (long long)row0,
                            (long long)(row0 + count - 1));
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    return rc;
}

/* What every command relies on in the rows it reads: lengths in
 * [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX]; bending angles finite in [-pi, pi]
 * on interior edges and NaN on boundary edges; positions finite within the
 * float range of mesh files.  out holds count rows of matrix which from
 * row0, or one column col of every row (col >= 0). */
static int check_values(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                        int64_t row0, int64_t count, int64_t col, const double *out)
{
    const elsa_topology *t = s->topo;
    const int64_t w = col >= 0 ? 1 : elsa_store_row_width(s, which);
    const double pi = 3.14159265358979323846 + 1e-12;
    int bad = 0; /* one pass without a branch per value, the culprit after */
    for (int64_t q = 0; q < count * w; q++) {
        double x = out[q];
        int64_t c = col >= 0 ? col : q % w;
        if (which == ELSA_STORE_LENGTHS)
            bad |= !elsa_length_ok(x);
        else if (which == ELSA_STORE_BENDING)
            bad |= t->edge_faces[2 * c] < 0 || t->edge_faces[2 * c + 1] < 0 ? !isnan(x)
                                                                             : !(fabs(x) <= pi);
        else
            bad |= !(fabs(x) <= FLT_MAX);
    }
    if (!bad)
        return ELSA_OK;
    const char *name;
    store_matrix_dataset(s, which, &name);
    for (int64_t q = 0; q < count * w; q++) {
        double x = out[q];
        int64_t c = col >= 0 ? col : q % w, row = col >= 0 ? row0 + q : row0 + q / w;
        if (which == ELSA_STORE_LENGTHS && !elsa_length_ok(x))
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld: edge %lld has length %g "
                              "(outside the lengths elsa takes, [%g, %g]; a damaged store?)",
                              s->path, name, (long long)row, (long long)c, x, ELSA_LENGTH_MIN,
                              ELSA_LENGTH_MAX);
        if (which == ELSA_STORE_BENDING) {
            int boundary = t->edge_faces[2 * c] < 0 || t->edge_faces[2 * c + 1] < 0;
            if (boundary && !isnan(x))
                return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld, edge %lld: a boundary "
                                  "edge has bending angle %g, not NaN (a damaged store?)",
                                  s->path, name, (long long)row, (long long)c, x);
            if (!boundary && !(fabs(x) <= pi))
                return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld, edge %lld: bending "
                                  "angle %g is not in [-pi, pi] (a damaged store?)", s->path,
                                  name, (long long)row, (long long)c, x);
        }
        if (which == ELSA_STORE_POSITIONS && !(fabs(x) <= FLT_MAX))
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld, vertex %lld: coordinate %g "
                              "is not finite within the float range (a damaged store?)",
                              s->path, name, (long long)row, (long long)(c / 3), x);
    }
    return ELSA_OK;
}

int elsa_store_rows(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                    int64_t row0, int64_t count, double *out)
{
    if (row0 < 0 || count < 0 || row0 + count > s->N)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: rows %lld..%lld are out of range (N = %lld)",
                          s->path, (long long)row0, (long long)(row0 + count - 1),
                          (long long)s->N);
    if (count == 0)
        return ELSA_OK;
    store_quiet q = store_quiet_begin();
    int rc = read_block(ctx, s, which, row0, count, 0, elsa_store_row_width(s, which), out);
    store_quiet_end(q);
    return rc ? rc : check_values(ctx, s, which, row0, count, -1, out);
}

int elsa_store_row(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which, int64_t row,
                   double *out)
{
    return elsa_store_rows(ctx, s, which, row, 1, out);
}

int elsa_store_column(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                      int64_t col, double *out)
{
    int64_t w = elsa_store_row_width(s, which);
    if (col < 0 || col >= w)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: column %lld is out of range (width %lld)",
                          s->path, (long long)col, (long long)w);
    if (s->N == 0)
        return ELSA_OK;
    store_quiet q = store_quiet_begin();
    int rc = read_block(ctx, s, which, 0, s->N, col, 1, out);
    store_quiet_end(q);
    return rc ? rc : check_values(ctx, s, which, 0, s->N, col, out);
}

/* One row's string of dataset d (names or sources), range-checked. */
static int row_string(elsa_context *ctx, const elsa_store *s, int64_t row, hid_t d,
                      const char *dname, size_t max, char *buf, size_t size)
{
    if (row < 0 || row >= s->N)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: row %lld is out of range (N = %lld)", s->path,
                          (long long)row, (long long)s->N);
    store_quiet q = store_quiet_begin();
    int rc = store_read_string(ctx, s, d, dname, max, row, buf, size);
    store_quiet_end(q);
    return rc;
}

int elsa_store_row_name(elsa_context *ctx, const elsa_store *s, int64_t row, char *buf,
                        size_t size)
{
    return row_string(ctx, s, row, s->d_names, "/shapes/names", ELSA_STORE_STRING_MAX, buf, size);
}

int elsa_store_row_source(elsa_context *ctx, const elsa_store *s, int64_t row, char *buf,
                          size_t size)
{
    return row_string(ctx, s, row, s->d_inputs, "/provenance/inputs", ELSA_STORE_SOURCE_MAX, buf,
                      size);
}

int elsa_store_row_mesh(elsa_context *ctx, const elsa_store *s, int64_t row, elsa_mesh **out)
{
    elsa_mesh *m = NULL;
    int rc = elsa_mesh_alloc(ctx, s->V, s->topo->F, &m);
    if (rc)
        return rc;
    memcpy(m->faces, s->topo->faces, 3 * sizeof(int32_t) * (size_t)s->topo->F);
    rc = elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, row, m->X);
    if (rc) {
        elsa_mesh_free(&m);
        return rc;
    }
    *out = m;
    return ELSA_OK;
}
