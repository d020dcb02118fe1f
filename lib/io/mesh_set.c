/* elsa io: a set of meshes of one connectivity (see mesh_set.h). */
#include "io/mesh_set.h"

#include <string.h>

static char *copy_string(elsa_context *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *c = elsa_malloc(ctx, n, 1);
    if (c)
        memcpy(c, s, n);
    return c;
}

int elsa_mesh_set_alloc(elsa_context *ctx, int32_t capacity, const elsa_topology *ref,
                        const char *ref_name, elsa_mesh_set **out)
{
    if (capacity < 1 || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "mesh set: room for %d meshes (need >= 1)",
                          capacity);
    if (ref && !ref_name)
        return elsa_error(ctx, ELSA_EUSAGE, "mesh set: a reference topology needs a name");
    elsa_mesh_set *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return ELSA_ENOMEM;
    memset(s, 0, sizeof *s);
    s->capacity = capacity;
    s->ref = ref;
    s->mesh = elsa_malloc(ctx, (size_t)capacity, sizeof *s->mesh);
    s->X = elsa_malloc(ctx, (size_t)capacity, sizeof *s->X);
    s->name = elsa_malloc(ctx, (size_t)capacity, sizeof *s->name);
    s->ref_name = ref_name ? copy_string(ctx, ref_name) : NULL;
    if (!s->mesh || !s->X || !s->name || (ref_name && !s->ref_name)) {
        elsa_mesh_set_free(&s);
        return ELSA_ENOMEM;
    }
    *out = s;
    return ELSA_OK;
}

void elsa_mesh_set_free(elsa_mesh_set **sp)
{
    if (!sp || !*sp)
        return;
    elsa_mesh_set *s = *sp;
    for (int32_t k = 0; k < s->K; k++) {
        elsa_mesh_free(&s->mesh[k]);
        elsa_free(s->name[k]);
    }
    elsa_free(s->mesh);
    elsa_free(s->X);
    elsa_free(s->name);
    elsa_free(s->ref_name);
    elsa_free(s);
    *sp = NULL;
}

/* ELSA_EINPUT naming m (called name) and the first difference from the
 * reference r (called ref), or ELSA_OK when they agree. */
static int check_connectivity(elsa_context *ctx, const elsa_mesh *r, const char *ref,
                              const elsa_mesh *m, const char *name)
{
    int32_t f = -1;
    int d = elsa_mesh_same_connectivity(r, m, &f);
    if (d == 1)
        return elsa_error(ctx, ELSA_EINPUT, "%s: has V %d F %d, %s has V %d F %d: the inputs "
                          "must share one connectivity", name, m->V, m->F, ref, r->V, r->F);
    if (d == 2) {
        const int32_t *p = r->faces + 3 * f, *q = m->faces + 3 * f;
        return elsa_error(ctx, ELSA_EINPUT, "%s: connectivity differs from %s first at face "
                          "%d: (%d %d %d) instead of (%d %d %d)", name, ref, f, q[0], q[1],
                          q[2], p[0], p[1], p[2]);
    }
    return ELSA_OK;
}

int elsa_mesh_set_add(elsa_context *ctx, elsa_mesh_set *s, const char *name, elsa_mesh **m)
{
    if (!m || !*m)
        return elsa_error(ctx, ELSA_EUSAGE, "mesh set: no mesh to add");
    int rc = ELSA_OK;
    if (!s || !name)
        rc = elsa_error(ctx, ELSA_EUSAGE, "mesh set: no set or no name");
    else if (s->K >= s->capacity)
        rc = elsa_error(ctx, ELSA_EUSAGE, "mesh set: full (%d meshes)", s->capacity);
    else if (s->ref) {
        const elsa_mesh r = {s->ref->V, s->ref->F, NULL, s->ref->faces};
        rc = check_connectivity(ctx, &r, s->ref_name, *m, name);
    } else if (s->K > 0)
        rc = check_connectivity(ctx, s->mesh[0], s->name[0], *m, name);
    char *copy = rc ? NULL : copy_string(ctx, name);
    if (!rc && !copy)
        rc = ELSA_ENOMEM;
    if (rc) {
        elsa_mesh_free(m);
        return rc;
    }
    s->mesh[s->K] = *m;
    s->X[s->K] = (*m)->X;
    s->name[s->K] = copy;
    s->K++;
    *m = NULL;
    return ELSA_OK;
}

int elsa_mesh_set_read(elsa_context *ctx, int32_t K, const char *const *paths,
                       const elsa_mesh_file_read_options *ro, const elsa_topology *ref,
                       const char *ref_name, elsa_mesh_set **out)
{
    if (!paths)
        return elsa_error(ctx, ELSA_EUSAGE, "mesh set: no paths");
    elsa_mesh_set *s = NULL;
    int rc = elsa_mesh_set_alloc(ctx, K, ref, ref_name, &s);
    for (int32_t k = 0; !rc && k < K; k++) {
        elsa_mesh *m = NULL;
        rc = elsa_mesh_read(ctx, paths[k], ro, &m, NULL);
        if (!rc)
            rc = elsa_mesh_set_add(ctx, s, paths[k], &m);
    }
    if (rc) {
        elsa_mesh_set_free(&s);
        return rc;
    }
    *out = s;
    return ELSA_OK;
}
