/* elsa mesh: topology from faces (edge ids, incidence, ordered one-rings,
 * components, boundary loops, Euler characteristic). */
#include "mesh/topology.h"

#include <stdlib.h>
#include <string.h>

void elsa_topology_free(elsa_topology **t)
{
    if (!t || !*t)
        return;
    elsa_topology *p = *t;
    elsa_free(p->faces);
    elsa_free(p->edges);
    elsa_free(p->edge_start);
    elsa_free(p->face_edges);
    elsa_free(p->edge_faces);
    elsa_free(p->ring_start);
    elsa_free(p->ring_vertex);
    elsa_free(p->ring_edge);
    elsa_free(p->ring_face);
    elsa_free(p->vertex_boundary);
    elsa_free(p->vertex_component);
    elsa_free(p);
    *t = NULL;
}

int32_t elsa_topology_edge(const elsa_topology *t, int32_t a, int32_t b)
{
    if (a > b) {
        int32_t s = a;
        a = b;
        b = s;
    }
    if (a < 0 || b >= t->V)
        return -1;
    int32_t lo = t->edge_start[a], hi = t->edge_start[a + 1] - 1;
    while (lo <= hi) {
        int32_t mid = lo + (hi - lo) / 2, m = t->edges[2 * mid + 1];
        if (m == b)
            return mid;
        if (m < b)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

static int check_faces(elsa_context *ctx, int32_t V, int32_t F, const int32_t *faces)
{
    if (F <= 0)
        return elsa_error(ctx, ELSA_EINPUT, "the mesh has no faces");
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

/* Sorted vertex triple of face f followed by f, for duplicate detection. */
typedef struct { int32_t v[3], f; } face_key;

static int face_key_cmp(const void *pa, const void *pb)
{
    const face_key *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (a->v[k] != b->v[k])
            return a->v[k] < b->v[k] ? -1 : 1;
    return a->f < b->f ? -1 : a->f > b->f;
}

static int check_duplicate_faces(elsa_context *ctx, int32_t F, const int32_t *faces)
{
    face_key *k = elsa_malloc(ctx, (size_t)F, sizeof *k);
    if (!k)
        return ELSA_ENOMEM;
    for (int32_t f = 0; f < F; f++) {
        int32_t a = faces[3 * f], b = faces[3 * f + 1], c = faces[3 * f + 2], s;
        if (a > b) { s = a; a = b; b = s; }
        if (b > c) { s = b; b = c; c = s; }
        if (a > b) { s = a; a = b; b = s; }
        k[f] = (face_key){{a, b, c}, f};
    }
    qsort(k, (size_t)F, sizeof *k, face_key_cmp);
    int rc = ELSA_OK;
    for (int32_t i = 1; i < F && !rc; i++)
        if (!memcmp(k[i].v, k[i - 1].v, sizeof k[i].v))
            rc = elsa_error(ctx, ELSA_EINPUT, "faces %d and %d: duplicated (same vertices %d %d %d)",
                            k[i - 1].f, k[i].f, k[i].v[0], k[i].v[1], k[i].v[2]);
    elsa_free(k);
    return rc;
}

/* Edge ids: bucket the 3F sides by their lower vertex (counting sort), sort
 * each bucket by the upper vertex, then merge equal keys. */
static int build_edges(elsa_context *ctx, elsa_topology *t)
{
    const int32_t V = t->V, F = t->F, H = 3 * F;
    int32_t *count = elsa_malloc(ctx, (size_t)V + 1, sizeof *count);
    int32_t *side = elsa_malloc(ctx, (size_t)H, sizeof *side); /* side ids 3f+k by bucket */
    t->face_edges = elsa_malloc(ctx, (size_t)H, sizeof(int32_t));
    t->edge_start = elsa_malloc(ctx, (size_t)V + 1, sizeof(int32_t));
    if (!count || !side || !t->face_edges || !t->edge_start) {
        elsa_free(count);
        elsa_free(side);
        return ELSA_ENOMEM;
    }
    const int32_t *fv = t->faces;
#define LO(h) (fv[h] < fv[3 * ((h) / 3) + ((h) % 3 + 1) % 3] ? fv[h] : fv[3 * ((h) / 3) + ((h) % 3 + 1) % 3])
#define HI(h) (fv[h] > fv[3 * ((h) / 3) + ((h) % 3 + 1) % 3] ? fv[h] : fv[3 * ((h) / 3) + ((h) % 3 + 1) % 3])
    for (int32_t h = 0; h < H; h++)
        count[LO(h) + 1]++;
    for (int32_t v = 0; v < V; v++)
        count[v + 1] += count[v];
    for (int32_t h = 0; h < H; h++)
        side[count[LO(h)]++] = h;
    /* count[v] now holds the end of bucket v; restore starts by shifting. */
    for (int32_t v = V; v > 0; v--)
        count[v] = count[v - 1];
    count[0] = 0;
    int32_t E = 0;
    for (int32_t v = 0; v < V; v++) {
        int32_t b0 = count[v], b1 = count[v + 1];
        for (int32_t i = b0 + 1; i < b1; i++) { /* insertion sort: buckets are small */
            int32_t h = side[i], j = i - 1;
            while (j >= b0 && (HI(side[j]) > HI(h) || (HI(side[j]) == HI(h) && side[j] > h))) {
                side[j + 1] = side[j];
                j--;
            }
            side[j + 1] = h;
        }
        t->edge_start[v] = E;
        for (int32_t i = b0; i < b1; i++) {
            if (i == b0 || HI(side[i]) != HI(side[i - 1]))
                E++;
            t->face_edges[side[i]] = E - 1;
        }
    }
    t->edge_start[V] = E;
    t->E = E;
    /* More than two sides on one edge: non-manifold (sides of an edge are
     * adjacent in its sorted bucket). */
    int rc = ELSA_OK;
    for (int32_t v = 0; v < V && !rc; v++)
        for (int32_t i = count[v] + 2; i < count[v + 1] && !rc; i++)
            if (HI(side[i]) == HI(side[i - 2]))
                rc = elsa_error(ctx, ELSA_EINPUT,
                                "edge (%d, %d): shared by more than two faces (%d, %d, %d): "
                                "non-manifold", v, HI(side[i]), side[i - 2] / 3, side[i - 1] / 3,
                                side[i] / 3);
    t->edges = elsa_malloc(ctx, (size_t)E * 2, sizeof(int32_t));
    t->edge_faces = elsa_malloc(ctx, (size_t)E * 2, sizeof(int32_t));
    if (!rc && (!t->edges || !t->edge_faces))
        rc = ELSA_ENOMEM;
    for (int32_t i = 0; i < 2 * E && !rc; i++)
        t->edge_faces[i] = -1;
    for (int32_t h = 0; h < H && !rc; h++) {
        int32_t e = t->face_edges[h], f = h / 3;
        int32_t a = fv[h], b = fv[3 * f + (h % 3 + 1) % 3];
        t->edges[2 * e] = LO(h);
        t->edges[2 * e + 1] = HI(h);
        int dir = a < b ? 0 : 1;
        if (t->edge_faces[2 * e + dir] >= 0)
            rc = elsa_error(ctx, ELSA_EINPUT,
                            "edge (%d, %d): faces %d and %d both run %d -> %d: inconsistent "
                            "orientation", LO(h), HI(h), t->edge_faces[2 * e + dir], f, a, b);
        else
            t->edge_faces[2 * e + dir] = f;
    }
#undef LO
#undef HI
    elsa_free(count);
    elsa_free(side);
    return rc;
}

/* Face on the side of edge (a, b) in which a -> b runs, or -1. */
static int32_t face_running(const elsa_topology *t, int32_t e, int32_t a, int32_t b)
{
    return t->edge_faces[2 * e + (a < b ? 0 : 1)];
}

static int corner_of(const int32_t *face, int32_t v)
{
    return face[0] == v ? 0 : face[1] == v ? 1 : 2;
}

/* Ordered one-rings: walk each vertex's fan counter-clockwise. */
static int build_rings(elsa_context *ctx, elsa_topology *t)
{
    const int32_t V = t->V, F = t->F;
    int32_t *nface = elsa_malloc(ctx, (size_t)V, sizeof *nface);
    int32_t *start = elsa_malloc(ctx, (size_t)V, sizeof *start); /* start corner 3f+c */
    t->ring_start = elsa_malloc(ctx, (size_t)V + 1, sizeof(int32_t));
    t->vertex_boundary = elsa_malloc(ctx, (size_t)V, 1);
    int rc = (!nface || !start || !t->ring_start || !t->vertex_boundary) ? ELSA_ENOMEM : ELSA_OK;
    for (int32_t v = 0; v < V && !rc; v++)
        start[v] = -1;
    /* Fan starts: the corner (v, w) whose side v -> w has no twin. */
    for (int32_t h = 0; h < 3 * F && !rc; h++) {
        int32_t f = h / 3, v = t->faces[h], w = t->faces[3 * f + (h % 3 + 1) % 3];
        nface[v]++;
        int32_t e = t->face_edges[h];
        int boundary = face_running(t, e, w, v) < 0;
        if (boundary) {
            if (t->vertex_boundary[v])
                rc = elsa_error(ctx, ELSA_EINPUT,
                                "vertex %d: non-manifold (pinched): its faces form more than "
                                "one fan (boundary passes through it twice)", v);
            t->vertex_boundary[v] = 1;
            start[v] = h;
        } else if (!t->vertex_boundary[v] &&
                   (start[v] < 0 || w < t->faces[3 * (start[v] / 3) + (start[v] % 3 + 1) % 3])) {
            start[v] = h; /* interior: the side to the lowest-id neighbour */
        }
    }
    for (int32_t v = 0; v < V && !rc; v++) {
        if (nface[v] == 0)
            rc = elsa_error(ctx, ELSA_EINPUT, "vertex %d: used by no face", v);
        t->ring_start[v + 1] = t->ring_start[v] + nface[v] + t->vertex_boundary[v];
    }
    if (!rc) {
        size_t n = (size_t)t->ring_start[V];
        t->ring_vertex = elsa_malloc(ctx, n, sizeof(int32_t));
        t->ring_edge = elsa_malloc(ctx, n, sizeof(int32_t));
        t->ring_face = elsa_malloc(ctx, n, sizeof(int32_t));
        if (!t->ring_vertex || !t->ring_edge || !t->ring_face)
            rc = ELSA_ENOMEM;
    }
    for (int32_t v = 0; v < V && !rc; v++) {
        int32_t i = t->ring_start[v], h = start[v], walked = 0;
        int32_t f = h / 3, c = h % 3;
        int32_t first = t->faces[3 * f + (c + 1) % 3];
        t->ring_vertex[i] = first;
        t->ring_edge[i] = t->face_edges[h];
        for (;;) {
            const int32_t *fa = t->faces + 3 * f;
            int32_t wn = fa[(c + 2) % 3];
            t->ring_face[i++] = f;
            walked++;
            if (walked >= nface[v] + t->vertex_boundary[v] ||
                (!t->vertex_boundary[v] && wn == first))
                break;
            int32_t en = t->face_edges[3 * f + (c + 2) % 3];
            t->ring_vertex[i] = wn;
            t->ring_edge[i] = en;
            f = face_running(t, en, v, wn);
            if (f < 0) { /* reached the end of a boundary fan */
                t->ring_face[i++] = -1;
                break;
            }
            c = corner_of(t->faces + 3 * f, v);
        }
        if (walked != nface[v])
            rc = elsa_error(ctx, ELSA_EINPUT,
                            "vertex %d: non-manifold (pinched): its %d faces form more than one "
                            "fan (one fan has %d)", v, nface[v], walked < nface[v] ? walked : nface[v]);
    }
    elsa_free(nface);
    elsa_free(start);
    return rc;
}

static int32_t uf_find(int32_t *parent, int32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static int build_counts(elsa_context *ctx, elsa_topology *t)
{
    const int32_t V = t->V, E = t->E;
    int32_t *parent = elsa_malloc(ctx, (size_t)V, sizeof *parent);
    int32_t *id = elsa_malloc(ctx, (size_t)V, sizeof *id);
    uint8_t *seen = elsa_malloc(ctx, (size_t)V, 1);
    t->vertex_component = elsa_malloc(ctx, (size_t)V, sizeof(int32_t));
    int rc = (!parent || !id || !seen || !t->vertex_component) ? ELSA_ENOMEM : ELSA_OK;
    if (!rc) {
        for (int32_t v = 0; v < V; v++) {
            parent[v] = v;
            id[v] = -1;
        }
        for (int32_t e = 0; e < E; e++) {
            int32_t a = uf_find(parent, t->edges[2 * e]), b = uf_find(parent, t->edges[2 * e + 1]);
            if (a != b)
                parent[a < b ? b : a] = a < b ? a : b;
            if (!elsa_topology_edge_interior(t, e))
                t->n_boundary_edges++;
        }
        t->n_components = 0;
        for (int32_t v = 0; v < V; v++) {
            int32_t r = uf_find(parent, v);
            if (id[r] < 0)
                id[r] = t->n_components++;
            t->vertex_component[v] = id[r];
            t->n_boundary_vertices += t->vertex_boundary[v];
        }
        /* Boundary loops: every boundary vertex has one outgoing boundary
         * side v -> w_0; follow them. */
        for (int32_t v = 0; v < V; v++) {
            if (!t->vertex_boundary[v] || seen[v])
                continue;
            t->n_boundary_loops++;
            for (int32_t u = v; !seen[u]; u = t->ring_vertex[t->ring_start[u]])
                seen[u] = 1;
        }
        t->euler = t->V - t->E + t->F;
        t->genus = (2 * t->n_components - t->n_boundary_loops - t->euler) / 2;
    }
    elsa_free(parent);
    elsa_free(id);
    elsa_free(seen);
    return rc;
}

int elsa_topology_alloc(elsa_context *ctx, int32_t V, int32_t F, const int32_t *faces,
                        elsa_topology **out)
{
    if (V < 0 || F < 0 || (F > 0 && !faces) || F > INT32_MAX / 3)
        return elsa_error(ctx, ELSA_EUSAGE, "topology: invalid sizes V=%d F=%d", V, F);
    int rc = check_faces(ctx, V, F, faces);
    if (rc)
        return rc;
    elsa_topology *t = elsa_malloc(ctx, 1, sizeof *t);
    if (!t)
        return ELSA_ENOMEM;
    t->V = V;
    t->F = F;
    t->faces = elsa_malloc(ctx, (size_t)F * 3, sizeof(int32_t));
    rc = t->faces ? ELSA_OK : ELSA_ENOMEM;
    if (!rc) {
        memcpy(t->faces, faces, sizeof(int32_t) * 3 * (size_t)F);
        rc = check_duplicate_faces(ctx, F, faces);
    }
    if (!rc)
        rc = build_edges(ctx, t);
    if (!rc)
        rc = build_rings(ctx, t);
    if (!rc)
        rc = build_counts(ctx, t);
    if (rc) {
        elsa_topology_free(&t);
        return rc;
    }
    *out = t;
    return ELSA_OK;
}
