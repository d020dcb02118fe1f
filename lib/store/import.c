/* elsa store: appending rows, and matching a mesh's faces to the template. */
#include "store/store_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/geometry.h"

/* Extends d to s->N + 1 rows and writes data (one row, memory type mtype)
 * at row s->N; data NULL only extends. */
static int write_row(elsa_context *ctx, const elsa_store *s, hid_t d, const char *dname,
                     hid_t mtype, const void *data)
{
    hid_t fs = H5Dget_space(d);
    int rank = fs < 0 ? -1 : H5Sget_simple_extent_ndims(fs);
    hsize_t dims[3], start[3] = {0, 0, 0}, count[3];
    int rc = ELSA_OK;
    if (rank < 1 || rank > 3 || H5Sget_simple_extent_dims(fs, dims, NULL) < 0) {
        rc = store_h5_error(ctx, s, ELSA_EIO, dname, "cannot get the shape");
        goto done;
    }
    H5Sclose(fs);
    fs = -1;
    dims[0] = (hsize_t)s->N + 1;
    if (H5Dset_extent(d, dims) < 0) {
        rc = store_h5_error(ctx, s, ELSA_EIO, dname, "cannot extend to %llu rows",
                            (unsigned long long)dims[0]);
        goto done;
    }
    if (!data)
        goto done;
    fs = H5Dget_space(d);
    for (int i = 0; i < rank; i++)
        count[i] = i == 0 ? 1 : dims[i];
    start[0] = (hsize_t)s->N;
    hid_t ms = H5Screate_simple(rank, count, NULL);
    if (fs < 0 || ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
        H5Dwrite(d, mtype, ms, fs, H5P_DEFAULT, data) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, dname, "cannot write row %lld", (long long)s->N);
    if (ms >= 0)
        H5Sclose(ms);
done:
    if (fs >= 0)
        H5Sclose(fs);
    return rc;
}

static int store_append(elsa_context *ctx, elsa_store *s, const char *name, const double *X,
                        const char *source)
{
    if (!s->writable)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: opened read-only; cannot append", s->path);
    if (s->broken)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: an earlier write failed; close the store",
                          s->path);
    if (!name || !*name)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: a row needs a name", s->path);
    if (strlen(name) >= ELSA_STORE_STRING_MAX)
        return elsa_error(ctx, ELSA_EUSAGE, "row name '%.40s...' is longer than %d bytes", name,
                          ELSA_STORE_STRING_MAX - 1);
    int rc = store_names_load(ctx, s);
    if (rc)
        return rc;
    int64_t other = store_names_find(&s->cache->names, name);
    if (other >= 0)
        return elsa_error(ctx, ELSA_EINPUT, "row name '%s' is already used by row %lld", name,
                          (long long)other);
    const elsa_topology *t = s->topo;
    for (int64_t i = 0; i < 3 * (int64_t)s->V; i++)
        if (!isfinite(X[i]))
            return elsa_error(ctx, ELSA_EINPUT, "vertex %lld: coordinate %d is %g",
                              (long long)(i / 3), (int)(i % 3), X[i]);
    double *L = s->work, *beta = s->work + t->E;
    elsa_mesh_edge_lengths(t, X, L);
    for (int32_t e = 0; e < t->E; e++)
        if (!(L[e] > 0))
            return elsa_error(ctx, ELSA_EINPUT, "edge %d (%d %d) has length 0", e,
                              t->edges[2 * e], t->edges[2 * e + 1]);
    elsa_mesh_bending_angles(t, X, beta);
    /* positions last: the shape of /shapes/positions defines N on open, and
     * an error midway leaves the uncommitted copy to be discarded anyway. */
    rc = write_row(ctx, s, s->d_names, "/shapes/names", 0, NULL);
    if (rc)
        return rc;
    rc = store_write_string(ctx, s, s->d_names, "/shapes/names", ELSA_STORE_STRING_MAX, s->N,
                            name);
    if (!rc)
        rc = write_row(ctx, s, s->d_inputs, "/provenance/inputs", 0, NULL);
    if (!rc)
        rc = store_write_string(ctx, s, s->d_inputs, "/provenance/inputs", ELSA_STORE_SOURCE_MAX,
                                s->N, source ? source : "");
    if (!rc)
        rc = write_row(ctx, s, s->d_lengths, "/shapes/lengths", H5T_NATIVE_DOUBLE, L);
    if (!rc)
        rc = write_row(ctx, s, s->d_bending, "/shapes/bending", H5T_NATIVE_DOUBLE, beta);
    if (!rc)
        rc = write_row(ctx, s, s->d_positions, "/shapes/positions", H5T_NATIVE_DOUBLE, X);
    if (!rc)
        rc = store_names_add(ctx, &s->cache->names, name, s->N);
    if (rc) {
        s->broken = 1; /* datasets may disagree in length now */
        return rc;
    }
    s->N++;
    return rc;
}

int elsa_store_append(elsa_context *ctx, elsa_store *s, const char *name, const double *X,
                      const char *source)
{
    store_quiet q = store_quiet_begin();
    int rc = store_append(ctx, s, name, X, source);
    store_quiet_end(q);
    return rc;
}

/* ---- matching faces ----------------------------------------------------------- */

static void sort3(const int32_t *f, int32_t *k)
{
    int32_t a = f[0], b = f[1], c = f[2], x;
    if (a > b) { x = a; a = b; b = x; }
    if (b > c) { x = b; b = c; c = x; }
    if (a > b) { x = a; a = b; b = x; }
    k[0] = a;
    k[1] = b;
    k[2] = c;
}

static int cmp_key(const void *pa, const void *pb)
{
    const int32_t *a = pa, *b = pb;
    for (int i = 0; i < 3; i++)
        if (a[i] != b[i])
            return a[i] < b[i] ? -1 : 1;
    return 0;
}

static int face_index_build(elsa_context *ctx, const elsa_store *s)
{
    store_face_index *fi = &s->cache->faces;
    if (fi->key)
        return ELSA_OK;
    const elsa_topology *t = s->topo;
    fi->key = elsa_malloc(ctx, 4 * (size_t)t->F, sizeof(int32_t));
    fi->used = elsa_malloc(ctx, (size_t)t->F, 1);
    if (!fi->key || !fi->used) {
        elsa_free(fi->key);
        elsa_free(fi->used);
        fi->key = NULL;
        fi->used = NULL;
        return ELSA_ENOMEM;
    }
    for (int32_t f = 0; f < t->F; f++) {
        sort3(t->faces + 3 * f, fi->key + 4 * f);
        fi->key[4 * f + 3] = f;
    }
    qsort(fi->key, (size_t)t->F, 4 * sizeof(int32_t), cmp_key);
    return ELSA_OK;
}

/* The template face with the vertex set of face q, or -1. */
static int32_t face_find(const elsa_store *s, const int32_t *q)
{
    int32_t k[4];
    sort3(q, k);
    const int32_t *hit =
        bsearch(k, s->cache->faces.key, (size_t)s->topo->F, 4 * sizeof(int32_t), cmp_key);
    return hit ? hit[3] : -1;
}

/* 0 same, 1 rotated (same winding), 2 reversed, 3 other vertices. */
static int face_relation(const int32_t *p, const int32_t *q)
{
    if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2])
        return 0;
    for (int r = 1; r < 3; r++)
        if (p[0] == q[r] && p[1] == q[(r + 1) % 3] && p[2] == q[(r + 2) % 3])
            return 1;
    for (int r = 0; r < 3; r++)
        if (p[0] == q[r] && p[1] == q[(r + 2) % 3] && p[2] == q[(r + 1) % 3])
            return 2;
    return 3;
}

static int store_append_mesh(elsa_context *ctx, elsa_store *s, const char *name,
                             const elsa_mesh *m, const char *source, int reorder,
                             elsa_store_match *match)
{
    const elsa_topology *t = s->topo;
    elsa_store_match mt = {0, 0, 0};
    if (m->V != s->V || m->F != t->F)
        return elsa_error(ctx, ELSA_EINPUT,
                          "has V %d and F %d, the store's template has V %d and F %d: another "
                          "connectivity",
                          m->V, m->F, s->V, t->F);
    int32_t first = -1;
    for (int32_t f = 0; f < t->F && first < 0; f++)
        if (memcmp(m->faces + 3 * f, t->faces + 3 * f, 3 * sizeof(int32_t)) != 0)
            first = f;
    if (first >= 0) {
        int rc = face_index_build(ctx, s);
        if (rc)
            return rc;
        if (!reorder) {
            const int32_t *q = m->faces + 3 * first, *p = t->faces + 3 * first;
            int rel = face_relation(p, q);
            int32_t at = face_find(s, q);
            const char *why =
                rel == 1 ? "the same triangle from another corner; --reorder matches it"
                : rel == 2 ? "the same triangle with the opposite winding; --reorder matches it"
                : at >= 0 ? "a template triangle listed at another index (faces in another "
                            "order); --reorder matches it"
                          : "no template face has these vertices: another connectivity";
            if (rel == 3 && at >= 0)
                return elsa_error(ctx, ELSA_EINPUT,
                                  "face %d is (%d %d %d), the template has (%d %d %d) there: %s "
                                  "(template face %d)",
                                  first, q[0], q[1], q[2], p[0], p[1], p[2], why, at);
            return elsa_error(ctx, ELSA_EINPUT,
                              "face %d is (%d %d %d), the template has (%d %d %d) there: %s",
                              first, q[0], q[1], q[2], p[0], p[1], p[2], why);
        }
        uint8_t *used = s->cache->faces.used;
        memset(used, 0, (size_t)t->F);
        for (int32_t f = 0; f < t->F; f++) {
            const int32_t *q = m->faces + 3 * f;
            int32_t at = face_find(s, q);
            if (at < 0)
                return elsa_error(ctx, ELSA_EINPUT,
                                  "face %d (%d %d %d) is not a triangle of the template: "
                                  "another connectivity",
                                  f, q[0], q[1], q[2]);
            if (used[at])
                return elsa_error(ctx, ELSA_EINPUT,
                                  "face %d (%d %d %d) repeats template face %d, listed earlier",
                                  f, q[0], q[1], q[2], at);
            used[at] = 1;
            int rel = face_relation(t->faces + 3 * at, q);
            mt.moved += at != f;
            mt.rotated += rel == 1;
            mt.reversed += rel == 2;
        }
    }
    int rc = store_append(ctx, s, name, m->X, source);
    if (!rc && match)
        *match = mt;
    return rc;
}

int elsa_store_append_mesh(elsa_context *ctx, elsa_store *s, const char *name,
                           const elsa_mesh *m, const char *source, int reorder,
                           elsa_store_match *match)
{
    store_quiet q = store_quiet_begin();
    int rc = store_append_mesh(ctx, s, name, m, source, reorder, match);
    store_quiet_end(q);
    return rc;
}
