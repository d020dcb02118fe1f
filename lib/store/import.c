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
    if (!store_text_ok(name, 1))
        return elsa_error(ctx, ELSA_EINPUT, "row name is not UTF-8 text without control "
                          "characters (a store holds UTF-8 names; rename the file)");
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

/* The template's triangles that meshes are matched against: the template
 * file's (F0 of them, before any repair) in a store with a source, else the
 * store's own. */
static const int32_t *template_faces(const elsa_store *s, int32_t *F0, int32_t *V0)
{
    const elsa_manifold *src = s->source;
    *F0 = src ? src->source_F : s->topo->F;
    *V0 = src ? src->source_V : s->V;
    return src ? src->source_faces : s->topo->faces;
}

static int face_index_build(elsa_context *ctx, const elsa_store *s)
{
    store_face_index *fi = &s->cache->faces;
    if (fi->key)
        return ELSA_OK;
    int32_t F, V;
    const int32_t *tf = template_faces(s, &F, &V);
    fi->key = elsa_malloc(ctx, 4 * (size_t)F, sizeof(int32_t));
    fi->used = elsa_malloc(ctx, (size_t)F, 1);
    if (!fi->key || !fi->used) {
        elsa_free(fi->key);
        elsa_free(fi->used);
        fi->key = NULL;
        fi->used = NULL;
        return ELSA_ENOMEM;
    }
    for (int32_t f = 0; f < F; f++) {
        sort3(tf + 3 * f, fi->key + 4 * f);
        fi->key[4 * f + 3] = f;
    }
    qsort(fi->key, (size_t)F, 4 * sizeof(int32_t), cmp_key); /* equal sets by face id */
    return ELSA_OK;
}

/* The first template face with the vertex set of face q that is not marked
 * used (used NULL: the first at all), or -1; *any is set to whether a face
 * with that vertex set exists at all. */
static int32_t face_find(const elsa_store *s, const int32_t *q, const uint8_t *used, int *any)
{
    int32_t k[3], F, V;
    template_faces(s, &F, &V);
    sort3(q, k);
    const int32_t *key = s->cache->faces.key;
    size_t lo = 0, hi = (size_t)F;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (cmp_key(key + 4 * mid, k) < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    *any = lo < (size_t)F && cmp_key(key + 4 * lo, k) == 0;
    for (; lo < (size_t)F && cmp_key(key + 4 * lo, k) == 0; lo++)
        if (!used || !used[key[4 * lo + 3]])
            return key[4 * lo + 3];
    return -1;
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

/* Without reorder: why face first of m differs from the template's. */
static int refuse_difference(elsa_context *ctx, const elsa_store *s, const int32_t *tf,
                             const int32_t *q, int32_t first)
{
    const int32_t *p = tf + 3 * first;
    int rel = face_relation(p, q), any;
    int32_t at = face_find(s, q, NULL, &any);
    const char *why =
        rel == 1 ? "the same triangle from another corner; reorder matches it"
        : rel == 2 ? "the same triangle with the opposite winding; reorder matches it"
        : at >= 0 ? "a template triangle listed at another index (faces in another "
                    "order); reorder matches it"
                  : "no template face has these vertices: another connectivity";
    if (rel == 3 && at >= 0)
        return elsa_error(ctx, ELSA_EINPUT,
                          "face %d is (%d %d %d), the template has (%d %d %d) there: %s "
                          "(template face %d)",
                          first, q[0], q[1], q[2], p[0], p[1], p[2], why, at);
    return elsa_error(ctx, ELSA_EINPUT,
                      "face %d is (%d %d %d), the template has (%d %d %d) there: %s", first,
                      q[0], q[1], q[2], p[0], p[1], p[2], why);
}

/* With reorder: every face of m is a template triangle, each as often as
 * the template lists it; counts what moved, rotated and reversed. */
static int match_reordered(elsa_context *ctx, const elsa_store *s, const int32_t *tf, int32_t F,
                           const elsa_mesh *m, elsa_store_match *mt)
{
    uint8_t *used = s->cache->faces.used;
    memset(used, 0, (size_t)F);
    for (int32_t f = 0; f < F; f++) {
        const int32_t *q = m->faces + 3 * f;
        int any;
        int32_t at = face_find(s, q, used, &any);
        if (!any)
            return elsa_error(ctx, ELSA_EINPUT,
                              "face %d (%d %d %d) is not a triangle of the template: another "
                              "connectivity",
                              f, q[0], q[1], q[2]);
        if (at < 0)
            return elsa_error(ctx, ELSA_EINPUT,
                              "face %d (%d %d %d) repeats a template face matched earlier "
                              "(the template lists it fewer times)",
                              f, q[0], q[1], q[2]);
        used[at] = 1;
        int rel = face_relation(tf + 3 * at, q);
        mt->moved += at != f;
        mt->rotated += rel == 1;
        mt->reversed += rel == 2;
    }
    return ELSA_OK;
}

static int store_append_mesh(elsa_context *ctx, elsa_store *s, const char *name,
                             const elsa_mesh *m, const char *source, int reorder,
                             elsa_store_match *match)
{
    int32_t F, V;
    const int32_t *tf = template_faces(s, &F, &V);
    elsa_store_match mt = {0, 0, 0};
    if (m->V != V || m->F != F)
        return elsa_error(ctx, ELSA_EINPUT,
                          "has V %d and F %d, the store's template %shas V %d and F %d: another "
                          "connectivity",
                          m->V, m->F, s->source ? "file (before its repair) " : "", V, F);
    int32_t first = -1;
    for (int32_t f = 0; f < F && first < 0; f++)
        if (memcmp(m->faces + 3 * f, tf + 3 * f, 3 * sizeof(int32_t)) != 0)
            first = f;
    if (first >= 0) {
        int rc = face_index_build(ctx, s);
        if (!rc)
            rc = reorder ? match_reordered(ctx, s, tf, F, m, &mt)
                         : refuse_difference(ctx, s, tf, m->faces + 3 * first, first);
        if (rc)
            return rc;
    }
    int rc;
    if (s->source) {
        double *X = elsa_malloc(ctx, 3 * (size_t)s->V, sizeof *X);
        if (!X)
            return ELSA_ENOMEM;
        elsa_manifold_positions(s->source, m->X, X);
        rc = store_append(ctx, s, name, X, source);
        elsa_free(X);
    } else {
        rc = store_append(ctx, s, name, m->X, source);
    }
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
