/* Makes hostile variants of an elsa store for the command-line tests:
 *   hostile_store IN OUT KIND [ARGS]
 * copies IN to OUT and changes OUT through HDF5 itself (so every checksum
 * is right and only the content is wrong).  KIND:
 *   rows N                 every row dataset (labels too) claims N rows
 *                          (H5Dset_extent)
 *   length ROW EDGE X      /shapes/lengths[ROW][EDGE] = X
 *   bending ROW EDGE X     /shapes/bending[ROW][EDGE] = X
 *   position ROW K X       /shapes/positions[ROW] flat index K = X
 *   name ROW HEX           /shapes/names[ROW] = the bytes given in hex
 *   label KEY ROW HEX      /shapes/labels/KEY[ROW] (made when absent)
 *   results-dataset        /results is a dataset, not a group
 *   corrupt DATASET        flips a byte inside DATASET's first chunk (its
 *                          checksum then fails)
 * Exit 0, or 1 with a message. */
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(const char *what)
{
    fprintf(stderr, "hostile_store: %s\n", what);
    return 1;
}

static int copy(const char *in, const char *out)
{
    FILE *a = fopen(in, "rb"), *b = fopen(out, "wb");
    if (!a || !b)
        return -1;
    char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0)
        if (fwrite(buf, 1, n, b) != n)
            return -1;
    fclose(a);
    return fclose(b);
}

static int set_extent(hid_t f, const char *name, hsize_t n)
{
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0)
        return -1;
    hid_t sp = H5Dget_space(d);
    hsize_t dims[3];
    int rank = H5Sget_simple_extent_dims(sp, dims, NULL);
    H5Sclose(sp);
    dims[0] = n;
    int rc = rank > 0 ? H5Dset_extent(d, dims) : -1;
    H5Dclose(d);
    return rc;
}

static int write_double(hid_t f, const char *name, int rank, hsize_t row, hsize_t k, double x)
{
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0)
        return -1;
    hid_t fs = H5Dget_space(d);
    hsize_t start[3] = {row, k, 0}, cnt[3] = {1, 1, 1};
    if (rank == 3) { /* flat index k of a V x 3 row */
        start[1] = k / 3;
        start[2] = k % 3;
    }
    hid_t ms = H5Screate_simple(1, cnt, NULL);
    int rc = H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0 ||
                     H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &x) < 0
                 ? -1
                 : 0;
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
    return rc;
}

static int write_string(hid_t f, const char *name, hsize_t row, const char *hex)
{
    char buf[256];
    memset(buf, 0, sizeof buf);
    size_t n = strlen(hex) / 2;
    if (n > 255)
        return -1;
    for (size_t i = 0; i < n; i++) {
        unsigned v;
        if (sscanf(hex + 2 * i, "%2x", &v) != 1)
            return -1;
        buf[i] = (char)v;
    }
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0)
        return -1;
    hid_t t = H5Dget_type(d);
    hid_t fs = H5Dget_space(d);
    hsize_t start = row, cnt = 1;
    hid_t ms = H5Screate_simple(1, &cnt, NULL);
    int rc = H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &cnt, NULL) < 0 ||
                     H5Dwrite(d, t, ms, fs, H5P_DEFAULT, buf) < 0
                 ? -1
                 : 0;
    H5Sclose(ms);
    H5Sclose(fs);
    H5Tclose(t);
    H5Dclose(d);
    return rc;
}

/* A label dataset like the store's own: N fixed strings of 256 bytes. */
static int make_label(hid_t f, const char *name)
{
    if (H5Lexists(f, name, H5P_DEFAULT) > 0)
        return 0;
    hid_t names = H5Dopen2(f, "/shapes/names", H5P_DEFAULT);
    hid_t sp = H5Dget_space(names);
    hsize_t n;
    H5Sget_simple_extent_dims(sp, &n, NULL);
    hsize_t maxd = H5S_UNLIMITED, chunk = 64;
    hid_t sp2 = H5Screate_simple(1, &n, &maxd);
    hid_t t = H5Dget_type(names);
    hid_t p = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(p, 1, &chunk);
    H5Pset_fletcher32(p);
    hid_t d = H5Dcreate2(f, name, t, sp2, H5P_DEFAULT, p, H5P_DEFAULT);
    char *zero = calloc(n, 256);
    int rc = d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, zero) < 0 ? -1 : 0;
    free(zero);
    if (d >= 0)
        H5Dclose(d);
    H5Pclose(p);
    H5Tclose(t);
    H5Sclose(sp2);
    H5Sclose(sp);
    H5Dclose(names);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 4)
        return fail("usage: hostile_store IN OUT KIND [ARGS]");
    const char *kind = argv[3];
    if (copy(argv[1], argv[2]))
        return fail("cannot copy");
    if (!strcmp(kind, "corrupt")) {
        if (argc < 5)
            return fail("corrupt DATASET");
        hid_t f = H5Fopen(argv[2], H5F_ACC_RDONLY, H5P_DEFAULT);
        hid_t d = f < 0 ? -1 : H5Dopen2(f, argv[4], H5P_DEFAULT);
        haddr_t addr = 0;
        hsize_t size = 0;
        hsize_t off[3] = {0, 0, 0};
        if (d < 0 || H5Dget_chunk_info_by_coord(d, off, NULL, &addr, &size) < 0 || !size)
            return fail("no chunk");
        H5Dclose(d);
        H5Fclose(f);
        FILE *b = fopen(argv[2], "r+b");
        if (!b || fseek(b, (long)(addr + size / 3), SEEK_SET))
            return fail("cannot seek");
        int c = fgetc(b);
        fseek(b, (long)(addr + size / 3), SEEK_SET);
        fputc(c ^ 0x5a, b);
        return fclose(b) ? fail("cannot write") : 0;
    }
    hid_t f = H5Fopen(argv[2], H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0)
        return fail("cannot open");
    int rc = -1;
    if (!strcmp(kind, "rows") && argc == 5) {
        hsize_t n = strtoull(argv[4], NULL, 10);
        const char *sets[] = {"/shapes/names", "/shapes/lengths", "/shapes/bending",
                              "/shapes/positions", "/provenance/inputs"};
        rc = 0;
        for (size_t i = 0; i < sizeof sets / sizeof *sets && !rc; i++)
            rc = set_extent(f, sets[i], n);
        /* and every label, so that all row datasets agree */
        hid_t g = rc ? -1 : H5Gopen2(f, "/shapes/labels", H5P_DEFAULT);
        hsize_t nl = 0;
        if (g >= 0 && H5Gget_num_objs(g, &nl) >= 0)
            for (hsize_t i = 0; i < nl && !rc; i++) {
                char key[300], path[400];
                H5Gget_objname_by_idx(g, i, key, sizeof key);
                snprintf(path, sizeof path, "/shapes/labels/%s", key);
                rc = set_extent(f, path, n);
            }
        if (g >= 0)
            H5Gclose(g);
    } else if (!strcmp(kind, "length") && argc == 7)
        rc = write_double(f, "/shapes/lengths", 2, strtoull(argv[4], NULL, 10),
                          strtoull(argv[5], NULL, 10), strtod(argv[6], NULL));
    else if (!strcmp(kind, "bending") && argc == 7)
        rc = write_double(f, "/shapes/bending", 2, strtoull(argv[4], NULL, 10),
                          strtoull(argv[5], NULL, 10), strtod(argv[6], NULL));
    else if (!strcmp(kind, "position") && argc == 7)
        rc = write_double(f, "/shapes/positions", 3, strtoull(argv[4], NULL, 10),
                          strtoull(argv[5], NULL, 10), strtod(argv[6], NULL));
    else if (!strcmp(kind, "name") && argc == 6)
        rc = write_string(f, "/shapes/names", strtoull(argv[4], NULL, 10), argv[5]);
    else if (!strcmp(kind, "label") && argc == 7) {
        char path[600];
        snprintf(path, sizeof path, "/shapes/labels/%s", argv[4]);
        rc = make_label(f, path);
        if (!rc)
            rc = write_string(f, path, strtoull(argv[5], NULL, 10), argv[6]);
    } else if (!strcmp(kind, "results-dataset")) {
        hsize_t one = 1;
        double x = 1;
        hid_t sp = H5Screate_simple(1, &one, NULL);
        rc = H5Ldelete(f, "/results", H5P_DEFAULT) < 0 ? -1 : 0;
        hid_t d = rc ? -1
                     : H5Dcreate2(f, "/results", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT,
                                  H5P_DEFAULT);
        rc = d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &x) < 0;
        if (d >= 0)
            H5Dclose(d);
        H5Sclose(sp);
    } else {
        H5Fclose(f);
        return fail("unknown kind or wrong arguments");
    }
    if (H5Fclose(f) < 0)
        rc = -1;
    return rc ? fail("HDF5 failed") : 0;
}
