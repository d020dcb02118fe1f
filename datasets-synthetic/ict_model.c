/* elsa synth: the ICT face model, read from the ICT-FaceKit OBJ folder or
 * from elsa's packed copy of it (one HDF5 file), and the packing. */
#include <dirent.h>
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/file.h"
#include "synth_internal.h"

#define ICT_FORMAT "elsa-ict-face-model"
#define ICT_DIVISOR 1e6 /* coordinates are integers / 1e6: the OBJs' 6 decimals */

struct ict_model {
    char path[4096];
    int packed;           /* 1: an HDF5 file, 0: a folder of OBJs */
    hid_t file;           /* packed: the open file */
    elsa_mesh *neutral;
    int32_t *neutral_um;  /* packed: V x 3, micro-units */
    int32_t *buf;         /* packed: V x 3 */
    int32_t identities;
};

static int is_file(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* ---- the OBJ folder ----------------------------------------------------------- */

/* Reads dir/name.obj (triangulated as fans), checks its connectivity against
 * ref (NULL: none). */
static int read_obj(elsa_context *ctx, const char *dir, const char *name, const elsa_mesh *ref,
                    elsa_mesh **out)
{
    char path[4200];
    if (snprintf(path, sizeof path, "%s/%s.obj", dir, name) >= (int)sizeof path)
        return elsa_error(ctx, ELSA_EUSAGE, "ICT model path too long");
    if (!is_file(path))
        return elsa_error(ctx, ELSA_EIO, "ICT model file '%s' not found", path);
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = 1;
    elsa_mesh *m = NULL;
    int rc = elsa_mesh_read(ctx, path, &ro, &m, NULL);
    if (rc)
        return rc;
    int32_t f = -1;
    if (ref && elsa_mesh_same_connectivity(ref, m, &f)) {
        elsa_mesh_free(&m);
        return elsa_error(ctx, ELSA_EINPUT, "%s: does not share neutral.obj's connectivity%s",
                          path, f >= 0 ? " (faces differ)" : " (V or F differ)");
    }
    *out = m;
    return ELSA_OK;
}

/* ---- the packed file ---------------------------------------------------------- */

/* Opens dataset name of m's file into *out and its rank sizes into dims,
 * checked: an integer array of that rank whose sizes are want[k] (any when
 * want[k] < 0); the message names the file and the dataset. */
static int dataset_dims(elsa_context *ctx, const struct ict_model *m, const char *name,
                        int rank, const int64_t *want, hsize_t *dims, hid_t *out)
{
    if (H5Lexists(m->file, name, H5P_DEFAULT) <= 0)
        return elsa_error(ctx, ELSA_EINPUT, "%s: no dataset %s (not a packed ICT model?)",
                          m->path, name);
    hid_t d = H5Dopen2(m->file, name, H5P_DEFAULT);
    hid_t sp = d < 0 ? -1 : H5Dget_space(d);
    int r = sp < 0 ? -1 : H5Sget_simple_extent_ndims(sp);
    int ok = r == rank && H5Sget_simple_extent_dims(sp, dims, NULL) == rank;
    hid_t t = d < 0 ? -1 : H5Dget_type(d);
    ok = ok && t >= 0 && H5Tget_class(t) == H5T_INTEGER;
    for (int k = 0; ok && k < rank; k++)
        ok = (want[k] < 0 || dims[k] == (hsize_t)want[k]) && dims[k] > 0 && dims[k] < 1u << 30;
    if (t >= 0)
        H5Tclose(t);
    if (sp >= 0)
        H5Sclose(sp);
    if (!ok) {
        if (d >= 0)
            H5Dclose(d);
        return elsa_error(ctx, ELSA_EINPUT, "%s: dataset %s: not an integer array of %s", m->path,
                          name, rank == 3 ? "identities x V x 3" : !strcmp(name, "/faces")
                                                                    ? "F x 3" : "V x 3");
    }
    *out = d;
    return ELSA_OK;
}

/* Reads dataset d (named name) into buf: all of it (rank 2), or entry index
 * of its first axis (rank 3). */
static int read_ints(elsa_context *ctx, const struct ict_model *m, const char *name, hid_t d,
                     int rank, hsize_t index, int32_t *buf)
{
    herr_t e;
    if (rank == 3) {
        hid_t fs = H5Dget_space(d);
        hsize_t dims[3];
        H5Sget_simple_extent_dims(fs, dims, NULL);
        hsize_t start[3] = {index, 0, 0}, count[3] = {1, dims[1], dims[2]};
        H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
        hid_t ms = H5Screate_simple(3, count, NULL);
        e = H5Dread(d, H5T_NATIVE_INT32, ms, fs, H5P_DEFAULT, buf);
        H5Sclose(ms);
        H5Sclose(fs);
    } else {
        e = H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    }
    if (e < 0)
        return elsa_error(ctx, ELSA_EINPUT, "%s: dataset %s: cannot be read (damaged)", m->path,
                          name);
    return ELSA_OK;
}

static int open_packed(elsa_context *ctx, struct ict_model *m)
{
    H5E_BEGIN_TRY { m->file = H5Fopen(m->path, H5F_ACC_RDONLY, H5P_DEFAULT); }
    H5E_END_TRY;
    if (m->file < 0)
        return elsa_error(ctx, ELSA_EINPUT, "%s: not an HDF5 file (a packed ICT model is one; "
                          "or give the ICT-FaceKit folder)", m->path);
    char fmt[64] = "";
    int rc = ELSA_OK;
    H5E_BEGIN_TRY {
        hid_t a = H5Aopen(m->file, "format", H5P_DEFAULT);
        hid_t t = a < 0 ? -1 : H5Aget_type(a);
        size_t n = t < 0 ? 0 : H5Tget_size(t);
        if (t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t) && n < sizeof fmt)
            H5Aread(a, t, fmt);
        if (t >= 0)
            H5Tclose(t);
        if (a >= 0)
            H5Aclose(a);
    }
    H5E_END_TRY;
    if (strcmp(fmt, ICT_FORMAT))
        return elsa_error(ctx, ELSA_EINPUT, "%s: attribute format is not '%s' (not a packed ICT "
                          "model)", m->path, ICT_FORMAT);
    hsize_t fd[2] = {0, 0}, nd[2] = {0, 0}, id[3] = {0, 0, 0};
    hid_t df = -1, dn = -1, di = -1;
    const int64_t any2[2] = {-1, 3};
    H5E_BEGIN_TRY {
        rc = dataset_dims(ctx, m, "/faces", 2, any2, fd, &df);
        if (!rc)
            rc = dataset_dims(ctx, m, "/neutral", 2, any2, nd, &dn);
        const int64_t want3[3] = {-1, (int64_t)nd[0], 3};
        if (!rc)
            rc = dataset_dims(ctx, m, "/identity", 3, want3, id, &di);
    }
    H5E_END_TRY;
    if (!rc) {
        const int32_t V = (int32_t)nd[0], F = (int32_t)fd[0];
        m->identities = (int32_t)id[0];
        m->neutral_um = elsa_malloc(ctx, (size_t)V * 3, sizeof(int32_t));
        m->buf = elsa_malloc(ctx, (size_t)V * 3, sizeof(int32_t));
        rc = m->neutral_um && m->buf ? elsa_mesh_alloc(ctx, V, F, &m->neutral) : ELSA_ENOMEM;
        if (!rc)
            rc = read_ints(ctx, m, "/faces", df, 2, 0, m->neutral->faces);
        if (!rc)
            rc = read_ints(ctx, m, "/neutral", dn, 2, 0, m->neutral_um);
        for (size_t j = 0; !rc && j < (size_t)V * 3; j++)
            m->neutral->X[j] = m->neutral_um[j] / ICT_DIVISOR;
        if (!rc && elsa_mesh_check(ctx, m->neutral))
            rc = elsa_error_prefix(ctx, "%s: /neutral and /faces: ", m->path);
    }
    if (df >= 0)
        H5Dclose(df);
    if (dn >= 0)
        H5Dclose(dn);
    if (di >= 0)
        H5Dclose(di);
    return rc;
}

/* Shape name's positions from the packed file: neutral + the stored change,
 * computed in micro-units and divided, as the OBJ's decimals read. */
static int packed_shape(elsa_context *ctx, struct ict_model *m, const char *name, double *X)
{
    const int32_t V = m->neutral->V;
    int identity = -1;
    if (!strncmp(name, "identity", 8))
        identity = atoi(name + 8);
    char dname[300];
    if (identity >= 0)
        snprintf(dname, sizeof dname, "/identity");
    else
        snprintf(dname, sizeof dname, "/expressions/%s", name);
    if (identity >= m->identities)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: no %s (%d identity modes)", m->path, name,
                          m->identities);
    hsize_t dims[3];
    hid_t d = -1;
    int rc;
    const int64_t want3[3] = {m->identities, V, 3}, want2[2] = {V, 3};
    H5E_BEGIN_TRY {
        if (identity < 0 && H5Lexists(m->file, "/expressions", H5P_DEFAULT) <= 0)
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: no group /expressions", m->path);
        else
            rc = dataset_dims(ctx, m, dname, identity >= 0 ? 3 : 2,
                              identity >= 0 ? want3 : want2, dims, &d);
        if (!rc)
            rc = read_ints(ctx, m, dname, d, identity >= 0 ? 3 : 2,
                           (hsize_t)(identity >= 0 ? identity : 0), m->buf);
    }
    H5E_END_TRY;
    if (d >= 0)
        H5Dclose(d);
    for (size_t j = 0; !rc && j < (size_t)V * 3; j++)
        X[j] = ((double)m->neutral_um[j] + (double)m->buf[j]) / ICT_DIVISOR;
    return rc;
}

/* ---- either ------------------------------------------------------------------- */

int ict_model_open(elsa_context *ctx, const char *path, int32_t want, ict_model **out)
{
    struct stat sb;
    if (!path || stat(path, &sb) != 0)
        return elsa_error(ctx, ELSA_EIO, "ICT model '%s' not found (%s); give --model FILE.h5 "
                          "(elsa's packed model) or the ICT-FaceKit folder of neutral.obj, "
                          "identity000.obj, ...", path ? path : "(none)",
                          path ? strerror(errno) : "no path");
    struct ict_model *m = elsa_malloc(ctx, 1, sizeof *m);
    if (!m)
        return ELSA_ENOMEM;
    memset(m, 0, sizeof *m);
    m->file = -1;
    snprintf(m->path, sizeof m->path, "%s", path);
    m->packed = !S_ISDIR(sb.st_mode);
    int rc;
    if (m->packed) {
        rc = open_packed(ctx, m);
    } else {
        for (;; m->identities++) {
            char p[4200];
            snprintf(p, sizeof p, "%s/identity%03d.obj", path, m->identities);
            if (!is_file(p))
                break;
        }
        rc = m->identities < want ? ELSA_OK : read_obj(ctx, path, "neutral", NULL, &m->neutral);
    }
    if (!rc && m->identities < want)
        rc = elsa_error(ctx, ELSA_EUSAGE, "%s: only %d identity %s%s, %d asked for", path,
                        m->identities, m->packed ? "mode" : "file", m->identities == 1 ? "" : "s",
                        want);
    if (rc) {
        ict_model_close(&m);
        return rc;
    }
    *out = m;
    return ELSA_OK;
}

const elsa_mesh *ict_model_neutral(const ict_model *m)
{
    return m->neutral;
}

int32_t ict_model_identities(const ict_model *m)
{
    return m->identities;
}

int ict_model_shape(elsa_context *ctx, ict_model *m, const char *name, double *X)
{
    if (m->packed)
        return packed_shape(ctx, m, name, X);
    elsa_mesh *s = NULL;
    int rc = read_obj(ctx, m->path, name, m->neutral, &s);
    if (!rc)
        memcpy(X, s->X, sizeof(double) * 3 * (size_t)s->V);
    elsa_mesh_free(&s);
    return rc;
}

void ict_model_close(ict_model **m)
{
    if (!m || !*m)
        return;
    if ((*m)->file >= 0)
        H5Fclose((*m)->file);
    elsa_mesh_free(&(*m)->neutral);
    elsa_free((*m)->neutral_um);
    elsa_free((*m)->buf);
    elsa_free(*m);
    *m = NULL;
}

/* ---- packing ------------------------------------------------------------------ */

/* X (n values) as micro-units into u: each value must be an integer number
 * of micro-units that reads back exactly (the OBJs' 6 decimals). */
static int to_micro(elsa_context *ctx, const char *file, const double *X, size_t n, int32_t *u)
{
    for (size_t j = 0; j < n; j++) {
        double r = nearbyint(X[j] * ICT_DIVISOR);
        if (!(fabs(r) < 2147483647.0) || r / ICT_DIVISOR != X[j])
            return elsa_error(ctx, ELSA_EINPUT, "%s: vertex %zu: coordinate %.17g is not a whole "
                              "number of millionths (the pack keeps 6 decimals exactly)", file,
                              j / 3, X[j]);
        u[j] = (int32_t)r;
    }
    return ELSA_OK;
}

/* Writes data (rank, dims) as a chunked, shuffled, deflated int32 dataset. */
static int write_ints(hid_t loc, const char *name, int rank, const hsize_t *dims,
                      const int32_t *data)
{
    hsize_t chunk[3] = {dims[0], dims[1], rank > 2 ? dims[2] : 0};
    if (rank == 3)
        chunk[0] = 1;
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(pl, rank, chunk);
    H5Pset_shuffle(pl);
    H5Pset_deflate(pl, 9);
    hid_t d = H5Dcreate2(loc, name, H5T_STD_I32LE, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
    herr_t e = d < 0 ? -1 : H5Dwrite(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    if (d >= 0)
        H5Dclose(d);
    H5Pclose(pl);
    H5Sclose(sp);
    return e < 0 ? -1 : 0;
}

static int write_attr(hid_t loc, const char *name, const char *value)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(value) + 1);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, t, value);
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(t);
    return e < 0 ? -1 : 0;
}

static int is_expression_file(const char *name)
{
    size_t n = strlen(name);
    return n > 4 && !strcmp(name + n - 4, ".obj") && strcmp(name, "neutral.obj") &&
           strncmp(name, "identity", 8);
}

static int name_cmp(const void *a, const void *b)
{
    return strcmp(a, b);
}

/* The expression shapes of folder (every OBJ but neutral and identityNNN),
 * sorted, without ".obj", into names (at most max); -1 when the folder
 * cannot be read (message in ctx). */
static int expression_names(elsa_context *ctx, const char *folder, char names[][64], int max)
{
    DIR *d = opendir(folder);
    if (!d) {
        elsa_error(ctx, ELSA_EIO, "%s: cannot read the folder: %s", folder, strerror(errno));
        return -1;
    }
    int n = 0;
    for (struct dirent *e; (e = readdir(d)) && n < max;)
        if (is_expression_file(e->d_name) && strlen(e->d_name) < 64 + 4)
            snprintf(names[n++], 64, "%.*s", (int)strlen(e->d_name) - 4, e->d_name);
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], name_cmp);
    return n;
}

int elsa_synth_ict_pack(elsa_context *ctx, const char *folder, const char *path)
{
    struct stat sb;
    if (!folder || stat(folder, &sb) != 0 || !S_ISDIR(sb.st_mode))
        return elsa_error(ctx, ELSA_EIO, "ICT model folder '%s' not found", folder ? folder : "");
    ict_model *m = NULL;
    int rc = ict_model_open(ctx, folder, 0, &m);
    if (rc)
        return rc;
    const elsa_mesh *n0 = m->neutral;
    const int32_t V = n0->V, K = m->identities;
    const size_t n3 = (size_t)V * 3;
    char names[64][64];
    int ne = expression_names(ctx, folder, names, 64);
    int32_t *nu = elsa_malloc(ctx, n3, sizeof *nu);
    int32_t *ids = elsa_malloc(ctx, (size_t)(K ? K : 1) * n3, sizeof *ids);
    int32_t *ex = elsa_malloc(ctx, (size_t)(ne > 0 ? ne : 1) * n3, sizeof *ex);
    double *X = elsa_malloc(ctx, n3, sizeof *X);
    rc = ne < 0 ? elsa_context_status(ctx) : nu && ids && ex && X ? ELSA_OK : ELSA_ENOMEM;
    char file[4200];
    if (!rc) {
        snprintf(file, sizeof file, "%s/neutral.obj", folder);
        rc = to_micro(ctx, file, n0->X, n3, nu);
    }
    for (int32_t i = 0; i < K + ne && !rc; i++) {
        char name[80];
        if (i < K)
            snprintf(name, sizeof name, "identity%03d", i);
        else
            snprintf(name, sizeof name, "%s", names[i - K]);
        int32_t *u = i < K ? ids + (size_t)i * n3 : ex + (size_t)(i - K) * n3;
        snprintf(file, sizeof file, "%s/%s.obj", folder, name);
        rc = ict_model_shape(ctx, m, name, X);
        if (!rc)
            rc = to_micro(ctx, file, X, n3, u);
        for (size_t j = 0; !rc && j < n3; j++)
            u[j] -= nu[j];
    }
    char tmp[4200];
    hid_t f = -1;
    if (!rc && snprintf(tmp, sizeof tmp, "%s.tmp-XXXXXX", path) >= (int)sizeof tmp)
        rc = elsa_error(ctx, ELSA_EIO, "%s: path too long", path);
    if (!rc) {
        int fd = elsa_file_temp(tmp);
        if (fd < 0)
            rc = elsa_error(ctx, ELSA_EIO, "%s: cannot create: %s", path, strerror(errno));
        else
            close(fd);
    }
    if (!rc) {
        H5E_BEGIN_TRY { f = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT); }
        H5E_END_TRY;
        hsize_t d2f[2] = {(hsize_t)n0->F, 3}, d2v[2] = {(hsize_t)V, 3};
        hsize_t d3[3] = {(hsize_t)(K ? K : 1), (hsize_t)V, 3};
        char source[600];
        snprintf(source, sizeof source, "ICT-FaceKit (USC Institute for Creative Technologies), "
                 "packed by elsa %s from %d meshes: coordinates are the int32 values / 1e6; "
                 "identity[i] and expressions/<name> hold shape - neutral", elsa_version(),
                 1 + K + ne);
        int bad = f < 0;
        bad = bad || write_attr(f, "format", ICT_FORMAT) || write_attr(f, "source", source) ||
              write_attr(f, "licence", "MIT (see LICENSE beside this file)") ||
              write_attr(f, "triangulation", "the OBJ quads split as fans (0 1 2, 0 2 3)");
        bad = bad || write_ints(f, "faces", 2, d2f, n0->faces) ||
              write_ints(f, "neutral", 2, d2v, nu) || write_ints(f, "identity", 3, d3, ids);
        hid_t g = bad ? -1 : H5Gcreate2(f, "expressions", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        bad = bad || g < 0;
        for (int i = 0; i < ne && !bad; i++)
            bad = write_ints(g, names[i], 2, d2v, ex + (size_t)i * n3) != 0;
        if (g >= 0)
            H5Gclose(g);
        if (f >= 0 && H5Fclose(f) < 0)
            bad = 1;
        if (bad || rename(tmp, path) != 0)
            rc = elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", path,
                            errno ? strerror(errno) : "HDF5 error");
    }
    if (rc && tmp[0] && !access(tmp, F_OK))
        unlink(tmp);
    elsa_free(nu);
    elsa_free(ids);
    elsa_free(ex);
    elsa_free(X);
    ict_model_close(&m);
    return rc;
}
