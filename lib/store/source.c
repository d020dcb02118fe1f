/* elsa store: /topology/source, the template file's triangles and the
 * repair that made the store's topology of them (mesh/manifold.h). */
#include "store/store_internal.h"

#include <stdio.h>
#include <string.h>

const elsa_manifold *elsa_store_source(const elsa_store *s)
{
    return s->source;
}

static int write_source(elsa_context *ctx, elsa_store *s, const elsa_manifold *m)
{
    hid_t g = H5Gcreate2(s->file, "/topology/source", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
        return store_h5_error(ctx, s, ELSA_EIO, "/topology/source", "cannot create group");
    const char *gn = "/topology/source";
    int rc = store_attr_string(ctx, s, g, gn, "description",
                               "the template file's triangles and the repair that made "
                               "/topology/faces of them: faces dropped as duplicates, vertices "
                               "removed with them, pinched vertices split into one per fan");
    if (!rc)
        rc = store_attr_int64(ctx, s, g, gn, "V", m->source_V);
    if (!rc)
        rc = store_attr_int64(ctx, s, g, gn, "dropped_faces", m->dropped);
    if (!rc)
        rc = store_attr_int64(ctx, s, g, gn, "removed_vertices", m->removed);
    if (!rc)
        rc = store_attr_int64(ctx, s, g, gn, "pinched_vertices", m->pinched);
    if (!rc)
        rc = store_attr_int64(ctx, s, g, gn, "added_vertices", m->added);
    H5Gclose(g);
    if (!rc)
        rc = store_write_ints(ctx, s, "/topology/source/faces", m->source_faces,
                              (hsize_t)m->source_F, 3,
                              "F0 x 3: the template file's triangles, in file vertex ids");
    if (!rc)
        rc = store_write_ints(ctx, s, "/topology/source/vertex", m->vertex_source, (hsize_t)m->V,
                              0, "V: the file vertex that each store vertex stands for");
    if (!rc)
        rc = store_write_ints(ctx, s, "/topology/source/face", m->face_source, (hsize_t)m->F, 0,
                              "F: the row of /topology/source/faces that each store face is");
    return rc;
}

static int source_set(elsa_context *ctx, elsa_store *s, const elsa_manifold *m)
{
    if (!s->creating || s->N > 0 || s->source)
        return elsa_error(ctx, ELSA_EUSAGE,
                          "%s: the source of the topology is set once, on a new store before "
                          "its first row",
                          s->path);
    const elsa_topology *t = s->topo;
    if (m->V != s->V || m->F != t->F ||
        memcmp(m->faces, t->faces, 3 * sizeof(int32_t) * (size_t)t->F) != 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: the manifold's faces are not the store's",
                          s->path);
    int rc = elsa_manifold_from_arrays(ctx, m->source_V, m->source_F, m->source_faces, m->V,
                                       m->F, m->faces, m->vertex_source, m->face_source,
                                       &s->source);
    if (rc)
        return rc;
    rc = write_source(ctx, s, m);
    if (rc) {
        elsa_manifold_free(&s->source);
        s->broken = 1;
    }
    return rc;
}

int elsa_store_source_set(elsa_context *ctx, elsa_store *s, const elsa_manifold *m)
{
    store_quiet q = store_quiet_begin();
    int rc = source_set(ctx, s, m);
    store_quiet_end(q);
    return rc;
}

/* Reads the int32 dataset name of rank 1 or 2 with dims[0] = rows (and
 * dims[1] = cols) into a new array *out. */
static int read_ints(elsa_context *ctx, const elsa_store *s, const char *name, hsize_t cols,
                     hsize_t *rows, int32_t **out)
{
    hsize_t dims[2] = {0, 0};
    hid_t d = store_open_checked(ctx, s, name, H5T_INTEGER, cols ? 2 : 1, dims, 0);
    if (d < 0)
        return elsa_context_status(ctx);
    int rc = ELSA_OK;
    if ((cols && dims[1] != cols) || dims[0] < 1 || dims[0] > INT32_MAX / 3)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: %s: shape [%llu%s] is not as expected", s->path,
                        name, (unsigned long long)dims[0], cols ? ",?" : "");
    int32_t *v = NULL;
    if (!rc && !(v = elsa_malloc(ctx, (size_t)dims[0] * (cols ? cols : 1), sizeof *v)))
        rc = ELSA_ENOMEM;
    if (!rc && H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, name, "cannot read (corrupted?)");
    H5Dclose(d);
    if (rc) {
        elsa_free(v);
        return rc;
    }
    *rows = dims[0];
    *out = v;
    return ELSA_OK;
}

static int read_int_attr(elsa_context *ctx, const elsa_store *s, const char *obj,
                         const char *key, long long *value)
{
    hid_t o = H5Oopen(s->file, obj, H5P_DEFAULT);
    hid_t a = o >= 0 && H5Aexists(o, key) > 0 ? H5Aopen(o, key, H5P_DEFAULT) : -1;
    hid_t t = a >= 0 ? H5Aget_type(a) : -1;
    int ok = t >= 0 && H5Tget_class(t) == H5T_INTEGER && H5Aread(a, H5T_NATIVE_LLONG, value) >= 0;
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    if (o >= 0)
        H5Oclose(o);
    return ok ? ELSA_OK
              : store_h5_error(ctx, s, ELSA_EINPUT, obj,
                               "missing or unreadable integer attribute '%s' (corrupted?)", key);
}

int store_source_read(elsa_context *ctx, elsa_store *s)
{
    int kind = elsa_store_path_kind(s, "/topology/source");
    if (kind == 0)
        return ELSA_OK;
    if (kind != 1)
        return elsa_error(ctx, ELSA_EINPUT, "%s: /topology/source: not a group (corrupted?)",
                          s->path);
    long long V0 = -1;
    int32_t *faces0 = NULL, *vertex = NULL, *face = NULL;
    hsize_t F0 = 0, nv = 0, nf = 0;
    int rc = read_int_attr(ctx, s, "/topology/source", "V", &V0);
    if (!rc && (V0 < 3 || V0 > INT32_MAX / 3))
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /topology/source: V = %lld is not valid", s->path,
                        V0);
    if (!rc)
        rc = read_ints(ctx, s, "/topology/source/faces", 3, &F0, &faces0);
    if (!rc)
        rc = read_ints(ctx, s, "/topology/source/vertex", 0, &nv, &vertex);
    if (!rc)
        rc = read_ints(ctx, s, "/topology/source/face", 0, &nf, &face);
    if (!rc && (nv != (hsize_t)s->V || nf != (hsize_t)s->topo->F))
        rc = elsa_error(ctx, ELSA_EINPUT,
                        "%s: /topology/source: maps %llu vertices and %llu faces, the store "
                        "has %d and %d (corrupted?)",
                        s->path, (unsigned long long)nv, (unsigned long long)nf, s->V,
                        s->topo->F);
    if (!rc) {
        rc = elsa_manifold_from_arrays(ctx, (int32_t)V0, (int32_t)F0, faces0, s->V, s->topo->F,
                                       s->topo->faces, vertex, face, &s->source);
        if (rc == ELSA_EINPUT || rc == ELSA_EUSAGE) { /* a damaged store: bad input */
            char why[512];
            snprintf(why, sizeof why, "%s", elsa_context_message(ctx));
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: /topology/source: %s", s->path, why);
        }
    }
    elsa_free(faces0);
    elsa_free(vertex);
    elsa_free(face);
    return rc;
}
