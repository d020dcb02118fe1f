/* elsa store: column stripes of selected rows read straight from the file. */
#include "store/store_internal.h"

#include "core/file.h"

#include <errno.h>
#include <string.h>
#include <unistd.h>

struct elsa_store_stripes {
    int fd;          /* a dup of HDF5's own descriptor */
    int64_t n;       /* selected rows */
    int64_t width;   /* doubles per row */
    int64_t *offset; /* n: byte offset of each selected row in the file */
    int verify;      /* chunks of one row: read_verified checks their checksums */
    uint32_t *stored;      /* n: the Fletcher-32 sum HDF5 stored after the row */
    store_fletcher *sum;   /* n: of the bytes summed so far */
    int64_t *summed;       /* n: bytes summed, a prefix of the row; -1: checked (or
                              nothing to check) */
    int64_t *row;          /* n: the store rows, for messages */
    const char *name;      /* the dataset's path, for messages */
    char path[4096]; /* for messages */
};

void elsa_store_stripes_free(elsa_store_stripes **r)
{
    if (!r || !*r)
        return;
    if ((*r)->fd >= 0)
        close((*r)->fd);
    elsa_free((*r)->offset);
    elsa_free((*r)->stored);
    elsa_free((*r)->sum);
    elsa_free((*r)->summed);
    elsa_free((*r)->row);
    elsa_free(*r);
    *r = NULL;
}

/* ELSA_OK when the rows of d lie in the file as plain float64 bytes, chunked
 * by whole rows, in a file read through the sec2 driver; *chunk_rows
 * receives the rows per chunk, *fletcher the position of the checksum
 * filter in the pipeline (-1: none). */
static int plain_layout(elsa_context *ctx, const elsa_store *s, hid_t d, const char *name,
                        int64_t width, hsize_t *chunk_rows, int *fletcher)
{
    *fletcher = -1;
    hid_t dcpl = H5Dget_create_plist(d), type = H5Dget_type(d), space = H5Dget_space(d);
    int rc = dcpl < 0 || type < 0 || space < 0
                 ? store_h5_error(ctx, s, ELSA_EIO, name, "cannot read the layout")
                 : ELSA_OK;
    hsize_t chunk[3] = {0, 0, 0};
    int rank = rc ? 0 : H5Sget_simple_extent_ndims(space);
    if (!rc && (rank < 2 || rank > 3 || H5Pget_layout(dcpl) != H5D_CHUNKED ||
                H5Pget_chunk(dcpl, rank, chunk) != rank ||
                (int64_t)chunk[1] * (rank == 3 ? (int64_t)chunk[2] : 1) != width))
        rc = elsa_error(ctx, ELSA_EUSAGE, "%s: %s is not chunked by whole rows", s->path, name);
    int nf = rc ? 0 : H5Pget_nfilters(dcpl);
    for (int i = 0; i < nf && !rc; i++) {
        unsigned flags = 0, conf = 0;
        size_t nelem = 0;
        char fname[64];
        H5Z_filter_t f = H5Pget_filter2(dcpl, (unsigned)i, &flags, &nelem, NULL, sizeof fname,
                                        fname, &conf);
        if (f == H5Z_FILTER_FLETCHER32)
            *fletcher = i;
        else
            rc = elsa_error(ctx, ELSA_EUSAGE, "%s: %s is filtered (%s): its rows are not "
                            "plain bytes", s->path, name, f == H5Z_FILTER_DEFLATE ? "deflate"
                            : f == H5Z_FILTER_SHUFFLE ? "shuffle" : "filter");
    }
    if (!rc && (H5Tequal(type, H5T_IEEE_F64LE) <= 0 ||
                H5Tequal(H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE) <= 0))
        rc = elsa_error(ctx, ELSA_EUSAGE, "%s: %s is not little-endian float64 on a "
                        "little-endian host", s->path, name);
    hid_t fapl = rc ? -1 : H5Fget_access_plist(s->file);
    if (!rc && (fapl < 0 || H5Pget_driver(fapl) != H5FD_SEC2))
        rc = elsa_error(ctx, ELSA_EUSAGE, "%s: not opened with the sec2 driver", s->path);
    if (fapl >= 0)
        H5Pclose(fapl);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (type >= 0)
        H5Tclose(type);
    if (space >= 0)
        H5Sclose(space);
    *chunk_rows = chunk[0];
    return rc;
}

/* A private descriptor of the file HDF5 reads (sec2, as plain_layout
 * checked) and the size of its user block, which chunk addresses are
 * relative to. */
static int file_descriptor(elsa_context *ctx, const elsa_store *s, int *fd, int64_t *base)
{
    hid_t fapl = H5Fget_access_plist(s->file), fcpl = H5Fget_create_plist(s->file);
    hsize_t ub = 0;
    void *handle = NULL;
    int rc = ELSA_OK;
    if (fapl < 0 || fcpl < 0 || H5Pget_userblock(fcpl, &ub) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, NULL, "cannot read the file properties");
    else if (H5Fget_vfd_handle(s->file, fapl, &handle) < 0 || !handle)
        rc = store_h5_error(ctx, s, ELSA_EIO, NULL, "cannot get the file descriptor");
    else if ((*fd = dup(*(int *)handle)) < 0)
        rc = elsa_error(ctx, ELSA_EIO, "%s: cannot duplicate the file descriptor: %s",
                        s->path, strerror(errno));
    if (fapl >= 0)
        H5Pclose(fapl);
    if (fcpl >= 0)
        H5Pclose(fcpl);
    *base = (int64_t)ub;
    return rc;
}

/* The byte offset of every selected row: one chunk-index lookup per chunk;
 * with r->verify also the checksum stored after each chunk that has one
 * (fletcher: its filter's position, its bit in the chunk's filter mask). */
static int row_offsets(elsa_context *ctx, const elsa_store *s, hid_t d, const char *name,
                       hsize_t cr, int fletcher, int64_t base, elsa_store_stripes *r,
                       const int64_t *rows)
{
    const int64_t row_bytes = 8 * r->width;
    unsigned mask = 0;
    hsize_t size = 0;
    hsize_t last = (hsize_t)-1;
    haddr_t addr = HADDR_UNDEF;
    for (int64_t i = 0; i < r->n; i++) {
        hsize_t origin[3] = {(hsize_t)rows[i] / cr * cr, 0, 0};
        if (origin[0] != last) {
            if (H5Dget_chunk_info_by_coord(d, origin, &mask, &addr, &size) < 0)
                return store_h5_error(ctx, s, ELSA_EIO, name, "cannot find the chunk of row "
                                      "%lld", (long long)rows[i]);
            if (addr == HADDR_UNDEF)
                return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld was never written",
                                  s->path, name, (long long)rows[i]);
            if ((int64_t)size < (int64_t)cr * row_bytes)
                return elsa_error(ctx, ELSA_EINPUT, "%s: %s: the chunk of row %lld holds %llu "
                                  "bytes, less than its rows", s->path, name,
                                  (long long)rows[i], (unsigned long long)size);
            last = origin[0];
        }
        r->offset[i] = base + (int64_t)addr + (int64_t)((hsize_t)rows[i] - origin[0]) * row_bytes;
        if (!r->verify)
            continue;
        r->summed[i] = -1;
        if (fletcher < 0 || (mask >> fletcher & 1u))
            continue; /* no checksum kept for this chunk */
        unsigned char le[4];
        if ((int64_t)size != row_bytes + 4)
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s: the chunk of row %lld holds %llu "
                              "bytes, not its %lld and a checksum", s->path, name,
                              (long long)rows[i], (unsigned long long)size,
                              (long long)row_bytes);
        if (elsa_file_pread_full(r->fd, le, 4, r->offset[i] + row_bytes))
            return elsa_error(ctx, ELSA_EIO, "%s: %s: cannot read the checksum of row %lld: %s",
                              s->path, name, (long long)rows[i],
                              errno ? strerror(errno) : "end of file");
        r->stored[i] = (uint32_t)le[0] | (uint32_t)le[1] << 8 | (uint32_t)le[2] << 16 |
                       (uint32_t)le[3] << 24;
        r->summed[i] = 0;
    }
    return ELSA_OK;
}

int elsa_store_stripes_plain(const elsa_store *s, elsa_store_matrix which)
{
    const char *name;
    hid_t d = store_matrix_dataset(s, which, &name);
    if (d < 0)
        return 0;
    store_quiet q = store_quiet_begin();
    hsize_t cr = 0;
    int fl = -1;
    int plain = !plain_layout(NULL, s, d, name, elsa_store_row_width(s, which), &cr, &fl);
    H5Eclear2(H5E_DEFAULT);
    store_quiet_end(q);
    return plain;
}

int elsa_store_stripes_alloc(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                             const int64_t *rows, int64_t n, elsa_store_stripes **out)
{
    *out = NULL;
    const char *name;
    hid_t d = store_matrix_dataset(s, which, &name);
    if (d < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: unknown matrix %d", s->path, (int)which);
    for (int64_t i = 0; i < n; i++)
        if (rows[i] < 0 || rows[i] >= s->N)
            return elsa_error(ctx, ELSA_EUSAGE, "%s: row %lld is out of range (N = %lld)",
                              s->path, (long long)rows[i], (long long)s->N);
    elsa_store_stripes *r = elsa_malloc(ctx, 1, sizeof *r);
    if (!r)
        return ELSA_ENOMEM;
    r->fd = -1;
    r->n = n;
    r->width = elsa_store_row_width(s, which);
    snprintf(r->path, sizeof r->path, "%s", s->path);
    r->offset = elsa_malloc(ctx, n > 0 ? (size_t)n : 1, sizeof *r->offset);
    store_quiet q = store_quiet_begin();
    hsize_t cr = 0;
    int64_t base = 0;
    int fletcher = -1;
    int rc = r->offset ? plain_layout(ctx, s, d, name, r->width, &cr, &fletcher) : ELSA_ENOMEM;
    /* a chunk of several rows can be checked only when all of them are read */
    r->verify = !rc && cr == 1;
    if (r->verify) {
        size_t m = n > 0 ? (size_t)n : 1;
        r->stored = elsa_malloc(ctx, m, sizeof *r->stored);
        r->sum = elsa_malloc(ctx, m, sizeof *r->sum);
        r->summed = elsa_malloc(ctx, m, sizeof *r->summed);
        r->row = elsa_malloc(ctx, m, sizeof *r->row);
        if (!r->stored || !r->sum || !r->summed || !r->row)
            rc = ELSA_ENOMEM;
        else
            memcpy(r->row, rows, sizeof *rows * (size_t)n);
        r->name = name;
    }
    /* rows appended or rewritten by this handle must reach the file first (the
     * chunk lookup below flushes the dataset's cached chunks too) */
    if (!rc && s->writable && H5Fflush(s->file, H5F_SCOPE_LOCAL) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, NULL, "cannot flush");
    if (!rc)
        rc = file_descriptor(ctx, s, &r->fd, &base);
    if (!rc)
        rc = row_offsets(ctx, s, d, name, cr, fletcher, base, r, rows);
    store_quiet_end(q);
    if (rc) {
        elsa_store_stripes_free(&r);
        return rc;
    }
    *out = r;
    return ELSA_OK;
}

int elsa_store_stripes_verifies(const elsa_store_stripes *r) { return r->verify; }

int64_t elsa_store_stripes_unverified(const elsa_store_stripes *r)
{
    int64_t u = 0;
    for (int64_t i = 0; i < r->n; i++)
        u += !r->verify || r->summed[i] >= 0;
    return u;
}

static int range_error(elsa_context *ctx, const elsa_store_stripes *r, int64_t i0, int64_t count,
                       int64_t col0, int64_t ncols)
{
    if (i0 >= 0 && count >= 0 && i0 + count <= r->n && col0 >= 0 && ncols >= 0 &&
        col0 + ncols <= r->width)
        return ELSA_OK;
    return elsa_error(ctx, ELSA_EUSAGE, "%s: rows %lld+%lld, columns %lld+%lld are out of range "
                      "(%lld x %lld)", r->path, (long long)i0, (long long)count,
                      (long long)col0, (long long)ncols, (long long)r->n, (long long)r->width);
}

static int row_read(elsa_context *ctx, const elsa_store_stripes *r, int64_t i, int64_t col0,
                    int64_t ncols, double *out)
{
    if (elsa_file_pread_full(r->fd, out, 8 * (size_t)ncols, r->offset[i] + 8 * col0))
        return elsa_error(ctx, ELSA_EIO, "%s: cannot read selected row %lld: %s", r->path,
                          (long long)i, errno ? strerror(errno) : "end of file");
    return ELSA_OK;
}

/* Sums columns col0.. of selected row i (in x) into its checksum when they
 * extend the prefix summed so far; at the row's end, compares. */
static int row_sum(elsa_context *ctx, elsa_store_stripes *r, int64_t i, int64_t col0,
                   int64_t ncols, const double *x)
{
    const int64_t row_bytes = 8 * r->width;
    if (r->summed[i] != 8 * col0)
        return ELSA_OK; /* checked, nothing to check, or not the next piece */
    store_fletcher_add(&r->sum[i], x, 8 * (uint64_t)ncols, (uint64_t)r->summed[i],
                       (uint64_t)row_bytes);
    r->summed[i] += 8 * ncols;
    if (r->summed[i] < row_bytes)
        return ELSA_OK;
    r->summed[i] = -1;
    uint32_t got = store_fletcher_value(&r->sum[i]), want = r->stored[i];
    /* HDF5 1.6 wrote the sum byte-swapped; HDF5 accepts both, so do we */
    uint32_t swapped = want >> 24 | (want >> 8 & 0xff00u) | (want << 8 & 0xff0000u) | want << 24;
    if (got == want || got == swapped)
        return ELSA_OK;
    return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld: checksum mismatch (stored %08x, the "
                      "data sum to %08x): the file is damaged", r->path, r->name,
                      (long long)r->row[i], want, got);
}

int elsa_store_stripes_read_verified(elsa_context *ctx, elsa_store_stripes *r, int64_t i0,
                                     int64_t count, int64_t col0, int64_t ncols, double *out)
{
    int rc = range_error(ctx, r, i0, count, col0, ncols);
    for (int64_t i = 0; i < count && !rc; i++) {
        rc = row_read(ctx, r, i0 + i, col0, ncols, out + i * ncols);
        if (!rc && r->verify)
            rc = row_sum(ctx, r, i0 + i, col0, ncols, out + i * ncols);
    }
    return rc;
}

int elsa_store_stripes_read(elsa_context *ctx, const elsa_store_stripes *r, int64_t i0,
                            int64_t count, int64_t col0, int64_t ncols, double *out)
{
    int rc = range_error(ctx, r, i0, count, col0, ncols);
    for (int64_t i = 0; i < count && !rc; i++)
        rc = row_read(ctx, r, i0 + i, col0, ncols, out + i * ncols);
    return rc;
}
