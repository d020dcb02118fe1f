/* elsa mesh: an oriented manifold from a file's triangles (duplicated faces
 * dropped, pinched vertices split), decided once for a set of meshes. */
#include "mesh/manifold.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

elsa_manifold_options elsa_manifold_options_default(void)
{
    elsa_manifold_options o = {0, 0};
    return o;
}

void elsa_manifold_free(elsa_manifold **m)
{
    if (!m || !*m)
        return;
    elsa_free((*m)->source_faces);
    elsa_free((*m)->faces);
    elsa_free((*m)->vertex_source);
    elsa_free((*m)->face_source);
    elsa_free(*m);
    *m = NULL;
}

int elsa_manifold_is_identity(const elsa_manifold *m)
{
    return m->V == m->source_V && m->F == m->source_F && m->dropped == 0 && m->added == 0;
}

void elsa_manifold_positions(const elsa_manifold *m, const double *source_X, double *X)
{
    for (int32_t v = 0; v < m->V; v++)
        memcpy(X + 3 * (size_t)v, source_X + 3 * (size_t)m->vertex_source[v], 3 * sizeof *X);
}

/* ---- sorted keys ----------------------------------------------------------- */

static int cmp_u64(const void *pa, const void *pb)
{
    uint64_t a = *(const uint64_t *)pa, b = *(const uint64_t *)pb;
    return a < b ? -1 : a > b;
}

static uint64_t pair_key(int32_t a, int32_t b)
{
    return (uint64_t)(uint32_t)a << 32 | (uint32_t)b;
}

/* How many times key occurs in the sorted array k[0..n-1]. */
static int64_t key_count(const uint64_t *k, size_t n, uint64_t key)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (k[mid] < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    size_t e = lo;
    while (e < n && k[e] == key)
        e++;
    return (int64_t)(e - lo);
}

/* Sorted vertex triple of a face and the face, for grouping duplicates. */
typedef struct face_key {
    int32_t v[3], f;
} face_key;

static int face_key_cmp(const void *pa, const void *pb)
{
    const face_key *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (a->v[k] != b->v[k])
            return a->v[k] < b->v[k] ? -1 : 1;
    return a->f < b->f ? -1 : a->f > b->f;
}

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

/* ---- the analysis ---------------------------------------------------------- */

typedef struct plan {
    int32_t V0, F0;
    const int32_t *faces;
    uint8_t *keep;        /* F0 */
    int32_t *cur;         /* 3 F0 corner vertex ids: source ids, or V0 + i for split copy i */
    int32_t *copy_of;     /* split copy i -> source vertex */
    int32_t n_copies, cap_copies;
    int32_t duplicated, dropped, pinched;
    int32_t dup_first[2], dup_reversed; /* the first duplicate (face, the face it repeats) */
    int32_t pin_first, pin_faces, pin_fans;
} plan;

/* 1 when face g runs along its edges against every face outside its group
 * (the group's faces are those of keys [g0, g1)). */
static int runs_against_outside(const plan *p, const uint64_t *dir, size_t nd, const face_key *k,
                                size_t g0, size_t g1, int32_t g)
{
    const int32_t *fg = p->faces + 3 * g;
    for (int s = 0; s < 3; s++) {
        int32_t a = fg[s], b = fg[(s + 1) % 3];
        int64_t same = key_count(dir, nd, pair_key(a, b)), inside = 0;
        for (size_t i = g0; i < g1; i++) {
            const int32_t *fi = p->faces + 3 * k[i].f;
            for (int t = 0; t < 3; t++)
                inside += fi[t] == a && fi[(t + 1) % 3] == b;
        }
        if (same > inside)
            return 0;
    }
    return 1;
}

/* Marks the faces to keep: every face outside a duplicate group, and per
 * group none or one (see the header). */
static int plan_duplicates(elsa_context *ctx, plan *p)
{
    const int32_t F = p->F0;
    face_key *k = elsa_malloc(ctx, (size_t)F, sizeof *k);
    uint64_t *und = elsa_malloc(ctx, 3 * (size_t)F, sizeof *und);
    uint64_t *dir = elsa_malloc(ctx, 3 * (size_t)F, sizeof *dir);
    if (!k || !und || !dir) {
        elsa_free(k);
        elsa_free(und);
        elsa_free(dir);
        return ELSA_ENOMEM;
    }
    for (int32_t f = 0; f < F; f++) {
        const int32_t *t = p->faces + 3 * f;
        sort3(t, k[f].v);
        k[f].f = f;
        for (int s = 0; s < 3; s++) {
            int32_t a = t[s], b = t[(s + 1) % 3];
            und[3 * f + s] = a < b ? pair_key(a, b) : pair_key(b, a);
            dir[3 * f + s] = pair_key(a, b);
        }
        p->keep[f] = 1;
    }
    qsort(k, (size_t)F, sizeof *k, face_key_cmp);
    qsort(und, 3 * (size_t)F, sizeof *und, cmp_u64);
    qsort(dir, 3 * (size_t)F, sizeof *dir, cmp_u64);
    for (size_t g0 = 0, g1; g0 < (size_t)F; g0 = g1) {
        for (g1 = g0 + 1; g1 < (size_t)F && !memcmp(k[g1].v, k[g0].v, sizeof k[g0].v); g1++)
            ;
        if (g1 - g0 < 2)
            continue;
        const int32_t n = (int32_t)(g1 - g0);
        p->duplicated += n - 1;
        if (p->dup_first[0] < 0 || k[g0 + 1].f < p->dup_first[0]) {
            const int32_t *a = p->faces + 3 * k[g0].f, *b = p->faces + 3 * k[g0 + 1].f;
            p->dup_first[0] = k[g0 + 1].f;
            p->dup_first[1] = k[g0].f;
            /* the same winding when b is a rotation of a */
            int same = 0;
            for (int r = 0; r < 3; r++)
                same |= a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3];
            p->dup_reversed = !same;
        }
        const int32_t *v = k[g0].v;
        int complete = 0; /* an edge with two faces outside the group */
        for (int s = 0; s < 3; s++) {
            int32_t a = v[s == 2 ? 0 : s], b = v[s == 0 ? 1 : 2];
            complete |= key_count(und, 3 * (size_t)F, pair_key(a, b)) - n >= 2;
        }
        int32_t kept = -1;
        if (!complete) {
            for (size_t i = g0; i < g1 && kept < 0; i++)
                if (runs_against_outside(p, dir, 3 * (size_t)F, k, g0, g1, k[i].f))
                    kept = k[i].f;
            if (kept < 0)
                kept = k[g0].f;
        }
        for (size_t i = g0; i < g1; i++)
            if (k[i].f != kept) {
                p->keep[k[i].f] = 0;
                p->dropped++;
            }
    }
    elsa_free(k);
    elsa_free(und);
    elsa_free(dir);
    return ELSA_OK;
}

static int32_t uf_find(int32_t *parent, int32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

/* The other corner ids of a vertex's faces: (w, local face index). */
typedef struct ring_pair {
    int32_t w, i;
} ring_pair;

static int ring_pair_cmp(const void *pa, const void *pb)
{
    const ring_pair *a = pa, *b = pb;
    if (a->w != b->w)
        return a->w < b->w ? -1 : 1;
    return a->i < b->i ? -1 : a->i > b->i;
}

/* Splits vertex v (its n kept corners c[0..n-1], in increasing face order)
 * into its fans when it has more than one and the split leaves no face
 * alone on an edge that had more.  Scratch: pairs (2n), parent, fan (n). */
static int split_vertex(elsa_context *ctx, plan *p, int32_t v, const int32_t *c, int32_t n,
                        ring_pair *pairs, int32_t *parent, int32_t *fan)
{
    for (int32_t i = 0; i < n; i++) {
        int32_t f = c[i] / 3, k = c[i] % 3;
        pairs[2 * i] = (ring_pair){p->cur[3 * f + (k + 1) % 3], i};
        pairs[2 * i + 1] = (ring_pair){p->cur[3 * f + (k + 2) % 3], i};
        parent[i] = i;
    }
    qsort(pairs, 2 * (size_t)n, sizeof *pairs, ring_pair_cmp);
    for (int32_t j = 0, e; j < 2 * n; j = e) {
        for (e = j + 1; e < 2 * n && pairs[e].w == pairs[j].w; e++)
            ;
        if (e - j == 2) {
            int32_t a = uf_find(parent, pairs[j].i), b = uf_find(parent, pairs[j + 1].i);
            if (a != b)
                parent[a > b ? a : b] = a < b ? a : b;
        }
    }
    /* fans numbered by their lowest face: the corners come in face order */
    int32_t fans = 0;
    for (int32_t i = 0; i < n; i++)
        fan[i] = -1;
    for (int32_t i = 0; i < n; i++) {
        int32_t r = uf_find(parent, i);
        if (fan[r] < 0)
            fan[r] = fans++;
        fan[i] = fan[r];
    }
    if (fans < 2)
        return ELSA_OK;
    /* an edge of three or more faces must keep at least two in each fan */
    for (int32_t j = 0, e; j < 2 * n; j = e) {
        for (e = j + 1; e < 2 * n && pairs[e].w == pairs[j].w; e++)
            ;
        if (e - j < 3)
            continue;
        for (int32_t a = j; a < e; a++) {
            int32_t same = 0;
            for (int32_t b = j; b < e; b++)
                same += fan[pairs[b].i] == fan[pairs[a].i];
            if (same == 1)
                return ELSA_OK;
        }
    }
    if (p->pin_first < 0) {
        p->pin_first = v;
        p->pin_faces = n;
        p->pin_fans = fans;
    }
    p->pinched++;
    if (p->n_copies + fans - 1 > p->cap_copies) {
        int32_t cap = 2 * p->cap_copies + fans + 16;
        int32_t *q = elsa_realloc(ctx, p->copy_of, (size_t)cap, sizeof *q);
        if (!q)
            return ELSA_ENOMEM;
        p->copy_of = q;
        p->cap_copies = cap;
    }
    int32_t base = p->V0 + p->n_copies;
    for (int32_t k = 1; k < fans; k++)
        p->copy_of[p->n_copies++] = v;
    for (int32_t i = 0; i < n; i++)
        if (fan[i] > 0)
            p->cur[c[i]] = base + fan[i] - 1;
    return ELSA_OK;
}

/* Visits the vertices in increasing id and splits the pinched ones. */
static int plan_splits(elsa_context *ctx, plan *p)
{
    const int32_t V = p->V0, F = p->F0;
    int32_t *start = elsa_malloc(ctx, (size_t)V + 1, sizeof *start);
    int32_t *corner = elsa_malloc(ctx, 3 * (size_t)F + 1, sizeof *corner);
    int32_t maxdeg = 0, rc = ELSA_OK;
    if (!start || !corner) {
        rc = ELSA_ENOMEM;
        goto done;
    }
    for (int32_t h = 0; h < 3 * F; h++)
        if (p->keep[h / 3])
            start[p->faces[h] + 1]++;
    for (int32_t v = 0; v < V; v++) {
        if (start[v + 1] > maxdeg)
            maxdeg = start[v + 1];
        start[v + 1] += start[v];
    }
    for (int32_t h = 0; h < 3 * F; h++) /* in face order within each vertex */
        if (p->keep[h / 3])
            corner[start[p->faces[h]]++] = h;
    for (int32_t v = V; v > 0; v--)
        start[v] = start[v - 1];
    start[0] = 0;
    ring_pair *pairs = elsa_malloc(ctx, 2 * (size_t)maxdeg + 1, sizeof *pairs);
    int32_t *parent = elsa_malloc(ctx, (size_t)maxdeg + 1, sizeof *parent);
    int32_t *fan = elsa_malloc(ctx, (size_t)maxdeg + 1, sizeof *fan);
    if (!pairs || !parent || !fan)
        rc = ELSA_ENOMEM;
    for (int32_t v = 0; v < V && !rc; v++)
        if (start[v + 1] - start[v] > 1)
            rc = split_vertex(ctx, p, v, corner + start[v], start[v + 1] - start[v], pairs,
                              parent, fan);
    elsa_free(pairs);
    elsa_free(parent);
    elsa_free(fan);
done:
    elsa_free(start);
    elsa_free(corner);
    return rc;
}

static int check_indices(elsa_context *ctx, int32_t V, int32_t F, const int32_t *faces)
{
    for (int32_t f = 0; f < F; f++) {
        const int32_t *t = faces + 3 * f;
        for (int k = 0; k < 3; k++)
            if (t[k] < 0 || t[k] >= V)
                return elsa_error(ctx, ELSA_EINPUT, "face %d: vertex index %d out of range 0..%d",
                                  f, t[k], V - 1);
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            return elsa_error(ctx, ELSA_EINPUT, "face %d: repeats a vertex (%d %d %d)", f, t[0],
                              t[1], t[2]);
    }
    return ELSA_OK;
}

/* The refusal of defects that opts do not repair. */
static int refuse(elsa_context *ctx, const plan *p, int dups, int pins)
{
    char a[256] = "", b[256] = "";
    if (dups)
        snprintf(a, sizeof a, "%d duplicated face%s (face %d repeats face %d%s%s)",
                 p->duplicated, p->duplicated == 1 ? "" : "s", p->dup_first[0], p->dup_first[1],
                 p->dup_reversed ? " with the opposite winding" : "",
                 p->duplicated > 1 ? ", ..." : "");
    if (pins)
        snprintf(b, sizeof b, "%d pinched %s (vertex %d: its %d faces form %d fans%s)",
                 p->pinched, p->pinched == 1 ? "vertex" : "vertices", p->pin_first,
                 p->pin_faces, p->pin_fans, p->pinched > 1 ? ", ..." : "");
    return elsa_error(ctx, ELSA_EINPUT, "%s%s%s", a,
                      dups && pins ? " and, once they are dropped, " : "",
                      b);
}

/* Numbers the kept vertices and builds the result. */
static int build(elsa_context *ctx, const plan *p, elsa_manifold **out)
{
    const int32_t V0 = p->V0, F0 = p->F0;
    int32_t *id = elsa_malloc(ctx, (size_t)V0, sizeof *id);
    uint8_t *used = elsa_malloc(ctx, (size_t)V0, 1), *any = elsa_malloc(ctx, (size_t)V0, 1);
    elsa_manifold *m = elsa_malloc(ctx, 1, sizeof *m);
    int rc = id && used && any && m ? ELSA_OK : ELSA_ENOMEM;
    if (!rc) {
        for (int32_t h = 0; h < 3 * F0; h++) {
            any[p->faces[h]] = 1;
            if (p->keep[h / 3])
                used[p->faces[h]] = 1;
        }
        int32_t V = 0;
        for (int32_t v = 0; v < V0; v++) {
            /* a vertex no face of the file uses stays, for the topology to name */
            id[v] = used[v] || !any[v] ? V++ : -1;
            m->removed += id[v] < 0;
        }
        m->source_V = V0;
        m->source_F = F0;
        m->V = V + p->n_copies;
        m->F = F0 - p->dropped;
        m->source_faces = elsa_malloc(ctx, 3 * (size_t)F0, sizeof(int32_t));
        m->faces = elsa_malloc(ctx, 3 * (size_t)m->F, sizeof(int32_t));
        m->vertex_source = elsa_malloc(ctx, (size_t)m->V, sizeof(int32_t));
        m->face_source = elsa_malloc(ctx, (size_t)m->F, sizeof(int32_t));
        if (!m->source_faces || !m->faces || !m->vertex_source || !m->face_source)
            rc = ELSA_ENOMEM;
        if (!rc) {
            memcpy(m->source_faces, p->faces, 3 * sizeof(int32_t) * (size_t)F0);
            for (int32_t v = 0; v < V0; v++)
                if (id[v] >= 0)
                    m->vertex_source[id[v]] = v;
            for (int32_t i = 0; i < p->n_copies; i++)
                m->vertex_source[V + i] = p->copy_of[i];
            int32_t f = 0;
            for (int32_t g = 0; g < F0; g++) {
                if (!p->keep[g])
                    continue;
                for (int k = 0; k < 3; k++) {
                    int32_t c = p->cur[3 * g + k];
                    m->faces[3 * f + k] = c < V0 ? id[c] : V + (c - V0);
                }
                m->face_source[f++] = g;
            }
            m->duplicated = p->duplicated;
            m->dropped = p->dropped;
            m->pinched = p->pinched;
            m->added = p->n_copies;
        }
    }
    elsa_free(id);
    elsa_free(used);
    elsa_free(any);
    if (rc) {
        elsa_manifold_free(&m);
        return rc;
    }
    *out = m;
    return ELSA_OK;
}

int elsa_manifold_alloc(elsa_context *ctx, int32_t V, int32_t F, const int32_t *faces,
                        const elsa_manifold_options *opts, elsa_manifold **out,
                        elsa_topology **topology, elsa_manifold_defects *found)
{
    if (V < 0 || F < 0 || (F > 0 && !faces) || F > INT32_MAX / 3 || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "manifold: invalid sizes V=%d F=%d", V, F);
    if (F == 0)
        return elsa_error(ctx, ELSA_EINPUT, "the mesh has no faces");
    int rc = check_indices(ctx, V, F, faces);
    if (rc)
        return rc;
    const elsa_manifold_options o = opts ? *opts : elsa_manifold_options_default();
    plan p;
    memset(&p, 0, sizeof p);
    p.V0 = V;
    p.F0 = F;
    p.faces = faces;
    p.dup_first[0] = p.dup_first[1] = p.pin_first = -1;
    p.keep = elsa_malloc(ctx, (size_t)F, 1);
    p.cur = elsa_malloc(ctx, 3 * (size_t)F, sizeof *p.cur);
    rc = p.keep && p.cur ? ELSA_OK : ELSA_ENOMEM;
    if (!rc) {
        memcpy(p.cur, faces, 3 * sizeof(int32_t) * (size_t)F);
        rc = plan_duplicates(ctx, &p);
    }
    if (!rc)
        rc = plan_splits(ctx, &p);
    if (!rc && found) {
        found->duplicated = p.duplicated;
        found->pinched = p.pinched;
    }
    const int dups = p.duplicated > 0 && !o.drop_duplicates;
    const int pins = p.pinched > 0 && !o.split_pinched;
    if (!rc && (dups || pins))
        rc = refuse(ctx, &p, dups, pins);
    elsa_manifold *m = NULL;
    if (!rc)
        rc = build(ctx, &p, &m);
    elsa_free(p.keep);
    elsa_free(p.cur);
    elsa_free(p.copy_of);
    elsa_topology *t = NULL;
    if (!rc) {
        rc = elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t);
        if (rc == ELSA_EINPUT && !elsa_manifold_is_identity(m))
            elsa_error_prefix(ctx,
                              "after dropping %d face%s and splitting %d pinched vert%s "
                              "(ids of the repaired mesh): ",
                              m->dropped, m->dropped == 1 ? "" : "s", m->pinched,
                              m->pinched == 1 ? "ex" : "ices");
    }
    if (rc) {
        elsa_manifold_free(&m);
        return rc;
    }
    if (topology)
        *topology = t;
    else
        elsa_topology_free(&t);
    *out = m;
    return ELSA_OK;
}

int elsa_manifold_from_arrays(elsa_context *ctx, int32_t source_V, int32_t source_F,
                              const int32_t *source_faces, int32_t V, int32_t F,
                              const int32_t *faces, const int32_t *vertex_source,
                              const int32_t *face_source, elsa_manifold **out)
{
    if (source_V < 0 || source_F < 1 || V < 1 || F < 1 || F > source_F ||
        source_F > INT32_MAX / 3 || !source_faces || !faces || !vertex_source || !face_source ||
        !out)
        return elsa_error(ctx, ELSA_EUSAGE, "manifold: invalid sizes or arrays");
    for (int32_t v = 0; v < V; v++)
        if (vertex_source[v] < 0 || vertex_source[v] >= source_V)
            return elsa_error(ctx, ELSA_EINPUT, "vertex %d: source vertex %d out of range 0..%d",
                              v, vertex_source[v], source_V - 1);
    for (int32_t f = 0; f < F; f++) {
        int32_t g = face_source[f];
        if (g < 0 || g >= source_F || (f > 0 && g <= face_source[f - 1]))
            return elsa_error(ctx, ELSA_EINPUT,
                              "face %d: source face %d out of range or order", f, g);
        for (int k = 0; k < 3; k++) {
            int32_t w = faces[3 * f + k];
            if (w < 0 || w >= V || vertex_source[w] != source_faces[3 * g + k])
                return elsa_error(ctx, ELSA_EINPUT,
                                  "face %d: is not source face %d with its vertices mapped", f, g);
        }
    }
    int rc = check_indices(ctx, source_V, source_F, source_faces);
    if (rc)
        return rc;
    elsa_manifold *m = elsa_malloc(ctx, 1, sizeof *m);
    int32_t *copies = elsa_malloc(ctx, (size_t)source_V, sizeof *copies);
    face_key *k = elsa_malloc(ctx, (size_t)source_F, sizeof *k);
    rc = m && copies && k ? ELSA_OK : ELSA_ENOMEM;
    if (!rc) {
        m->source_V = source_V;
        m->source_F = source_F;
        m->V = V;
        m->F = F;
        m->source_faces = elsa_malloc(ctx, 3 * (size_t)source_F, sizeof(int32_t));
        m->faces = elsa_malloc(ctx, 3 * (size_t)F, sizeof(int32_t));
        m->vertex_source = elsa_malloc(ctx, (size_t)V, sizeof(int32_t));
        m->face_source = elsa_malloc(ctx, (size_t)F, sizeof(int32_t));
        if (!m->source_faces || !m->faces || !m->vertex_source || !m->face_source)
            rc = ELSA_ENOMEM;
    }
    if (!rc) {
        memcpy(m->source_faces, source_faces, 3 * sizeof(int32_t) * (size_t)source_F);
        memcpy(m->faces, faces, 3 * sizeof(int32_t) * (size_t)F);
        memcpy(m->vertex_source, vertex_source, sizeof(int32_t) * (size_t)V);
        memcpy(m->face_source, face_source, sizeof(int32_t) * (size_t)F);
        for (int32_t v = 0; v < V; v++)
            copies[vertex_source[v]]++;
        for (int32_t v = 0; v < source_V; v++) {
            m->pinched += copies[v] > 1;
            m->added += copies[v] > 1 ? copies[v] - 1 : 0;
        }
        for (int32_t g = 0; g < source_F; g++) {
            sort3(source_faces + 3 * g, k[g].v);
            k[g].f = g;
        }
        qsort(k, (size_t)source_F, sizeof *k, face_key_cmp);
        for (int32_t g = 1; g < source_F; g++)
            m->duplicated += !memcmp(k[g].v, k[g - 1].v, sizeof k[g].v);
        m->dropped = source_F - F;
        /* removed: source vertices some source face uses that no vertex stands for */
        for (int32_t h = 0; h < 3 * source_F; h++)
            if (copies[source_faces[h]] == 0) {
                copies[source_faces[h]] = -1;
                m->removed++;
            }
    }
    elsa_free(copies);
    elsa_free(k);
    if (rc) {
        elsa_manifold_free(&m);
        return rc;
    }
    *out = m;
    return ELSA_OK;
}
