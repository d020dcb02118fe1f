/* elsa mesh: self-intersections through a box tree and exact tests.
 *
 * The faces are sorted along a Morton curve through their box centres, and
 * the tree is the binary radix tree of their codes: a node splits its
 * faces where the highest code bit in which they differ changes, which is
 * the middle of the cell they share along one axis (a spatial median
 * split; runs of equal codes split by count), down to leaves of at most
 * LEAF_SIZE faces.  The sort is three linear passes and every split a
 * binary search, so the build costs little more than reading the faces;
 * object median splits along the longest axis make a somewhat better tree
 * but need passes over all faces at every level, more than the traversal
 * gains back.
 *
 * The tree lives in arrays: nodes in depth-first order (the left child of
 * node i is i + 1, the right one node_right[i], -1 for a leaf), each node
 * covering the slots node_first .. node_first + node_count - 1 of the tree
 * order (slot_face: the non-degenerate faces).  Boxes are floats rounded
 * outwards from the double corners, per slot and per node, struct of
 * arrays.
 */
#include "mesh/intersect.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "mesh/predicates.h"
#include "mesh/triangle_pair_internal.h"

/* Faces per leaf: a leaf tests its faces against each other directly, 8 at
 * a time (two SSE registers of 4 floats, one bit per face in a mask). */
#define LEAF_SIZE 8
/* Node pairs pending in the traversal: each step goes down a level in one
 * of the pair and leaves at most 2 siblings behind, so at most 4 per tree
 * level; the tree has fewer than 30 + 31 + 1 levels. */
#define STACK_SIZE 256

/* A non-degenerate face, its corners and its box (floats rounded
 * outwards), made in face order. */
struct face_item {
    float lo[3], hi[3];
    int32_t face, corner[3];
};

struct elsa_intersector {
    const elsa_topology *t;
    int32_t n;            /* faces in the tree (the non-degenerate ones) */
    int32_t n_nodes, max_nodes;
    struct face_item *items; /* F (first n used) */
    uint64_t *key, *key2; /* F each: Morton code << 32 | item, sorted (key2 for sorting) */
    int32_t *slot_face;   /* F: the faces in tree order (first n used) */
    int32_t *corner;      /* 3 F: the corners of the face in each slot */
    float *lo[3], *hi[3]; /* F each: face boxes, by slot */
    int32_t *node_first, *node_count, *node_right;
    float *node_lo[3], *node_hi[3];
    uint8_t *flags;       /* F: ELSA_INTERSECT_* bits */
    int32_t *pairs;       /* 2 x pair_capacity */
    int64_t n_pairs, pair_capacity;
};

/* ---- one pair ----------------------------------------------------------- */

/* The exact test for faces A and B (corner ids), neither degenerate, by the
 * corners they share. */
static int pair_intersect(const int32_t *A, const int32_t *B, const double *X)
{
    /* bit 3 i + j: corner i of A is corner j of B (at most one per row and
     * column: faces repeat no vertex) */
    unsigned same = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            same |= (unsigned)(A[i] == B[j]) << (3 * i + j);
#define P(v) (X + 3 * (size_t)(v))
    if (!same)
        return elsa_triangles_meet(P(A[0]), P(A[1]), P(A[2]), P(B[0]), P(B[1]), P(B[2]));
    int first = __builtin_ctz(same), ia = first / 3, ib = first % 3;
    same &= same - 1;
    if (!same)
        return elsa_triangles_meet_beyond_vertex(P(A[ia]), P(A[(ia + 1) % 3]), P(A[(ia + 2) % 3]),
                                                 P(B[(ib + 1) % 3]), P(B[(ib + 2) % 3]));
    /* an edge: the corners opposite it are 3 - i - i' and 3 - j - j' */
    int second = __builtin_ctz(same), ja = second / 3, jb = second % 3;
    return elsa_triangles_fold_onto(P(A[ia]), P(A[ja]), P(A[3 - ia - ja]), P(B[3 - ib - jb]));
#undef P
}

static int face_degenerate(const int32_t *A, const double *X)
{
    return elsa_triangle_degenerate(X + 3 * (size_t)A[0], X + 3 * (size_t)A[1],
                                    X + 3 * (size_t)A[2]);
}

int elsa_mesh_face_pair_intersect(const elsa_topology *t, const double *X, int32_t f, int32_t g)
{
    const int32_t *A = t->faces + 3 * (size_t)f, *B = t->faces + 3 * (size_t)g;
    if (f == g || face_degenerate(A, X) || face_degenerate(B, X))
        return 0;
    return pair_intersect(A, B, X);
}

/* ---- the intersector ---------------------------------------------------- */

void elsa_intersector_free(elsa_intersector **it)
{
    if (!it || !*it)
        return;
    elsa_intersector *s = *it;
    elsa_free(s->items);
    elsa_free(s->key);
    elsa_free(s->key2);
    elsa_free(s->slot_face);
    elsa_free(s->corner);
    for (int k = 0; k < 3; k++) {
        elsa_free(s->lo[k]);
        elsa_free(s->hi[k]);
        elsa_free(s->node_lo[k]);
        elsa_free(s->node_hi[k]);
    }
    elsa_free(s->node_first);
    elsa_free(s->node_count);
    elsa_free(s->node_right);
    elsa_free(s->flags);
    elsa_free(s->pairs);
    elsa_free(s);
    *it = NULL;
}

/* Makes room for n nodes (keeping those there); ELSA_ENOMEM leaves the
 * room as it was. */
static int grow_nodes(elsa_context *ctx, elsa_intersector *s, int32_t n)
{
    if (n <= s->max_nodes)
        return ELSA_OK;
    int32_t **ints[3] = {&s->node_first, &s->node_count, &s->node_right};
    for (int i = 0; i < 3; i++) {
        int32_t *p = elsa_realloc(ctx, *ints[i], (size_t)n, sizeof(int32_t));
        if (!p)
            return ELSA_ENOMEM;
        *ints[i] = p;
    }
    for (int k = 0; k < 3; k++) {
        float *p = elsa_realloc(ctx, s->node_lo[k], (size_t)n, sizeof(float));
        if (!p)
            return ELSA_ENOMEM;
        s->node_lo[k] = p;
        p = elsa_realloc(ctx, s->node_hi[k], (size_t)n, sizeof(float));
        if (!p)
            return ELSA_ENOMEM;
        s->node_hi[k] = p;
    }
    s->max_nodes = n;
    return ELSA_OK;
}

int elsa_intersector_alloc(elsa_context *ctx, const elsa_topology *t, elsa_intersector **out)
{
    if (!t || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "intersector: NULL topology or output");
    elsa_intersector *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return ELSA_ENOMEM;
    size_t F = (size_t)t->F;
    s->t = t;
    /* room for the nodes of a tree whose leaves hold 4 faces on average
     * (meshes give about 5); a call that needs more makes it (at most
     * 2 F - 1 nodes: one leaf per face) */
    s->max_nodes = t->F / 2 + 1;
    size_t N = (size_t)s->max_nodes;
    int ok = (s->items = elsa_malloc_large(ctx, F, sizeof(struct face_item))) &&
             (s->key = elsa_malloc_large(ctx, F, sizeof(uint64_t))) &&
             (s->key2 = elsa_malloc_large(ctx, F, sizeof(uint64_t))) &&
             (s->slot_face = elsa_malloc_large(ctx, F, sizeof(int32_t))) &&
             (s->corner = elsa_malloc_large(ctx, 3 * F, sizeof(int32_t)));
    for (int k = 0; k < 3 && ok; k++)
        ok = (s->lo[k] = elsa_malloc_large(ctx, F + LEAF_SIZE, sizeof(float))) &&
             (s->hi[k] = elsa_malloc_large(ctx, F + LEAF_SIZE, sizeof(float))) &&
             (s->node_lo[k] = elsa_malloc(ctx, N, sizeof(float))) &&
             (s->node_hi[k] = elsa_malloc(ctx, N, sizeof(float)));
    ok = ok && (s->node_first = elsa_malloc(ctx, N, sizeof(int32_t))) &&
         (s->node_count = elsa_malloc(ctx, N, sizeof(int32_t))) &&
         (s->node_right = elsa_malloc(ctx, N, sizeof(int32_t))) &&
         (s->flags = elsa_malloc_large(ctx, F, 1)) &&
         (s->pairs = elsa_malloc(ctx, 2 * 64, sizeof(int32_t)));
    if (!ok) {
        elsa_intersector_free(&s);
        return ELSA_ENOMEM;
    }
    s->pair_capacity = 64;
    *out = s;
    return ELSA_OK;
}

const int32_t *elsa_intersector_pairs(const elsa_intersector *it, int64_t *n)
{
    if (n)
        *n = it ? it->n_pairs : 0;
    return it ? it->pairs : NULL;
}

/* ---- input and face boxes ----------------------------------------------- */

static int check_positions(elsa_context *ctx, int32_t V, const double *X)
{
    for (int32_t v = 0; v < V; v++)
        for (int k = 0; k < 3; k++) {
            double x = X[3 * (size_t)v + k];
            if (!isfinite(x))
                return elsa_error(ctx, ELSA_EINPUT, "vertex %d: coordinate %c is %g (not finite)",
                                  (int)v, "xyz"[k], x);
            if (!elsa_predicate_in_range(x))
                return elsa_error(ctx, ELSA_EINPUT,
                                  "vertex %d: coordinate %c = %.17g is outside the range of the "
                                  "exact predicates (0 or a magnitude in 2^-200 .. 2^200)",
                                  (int)v, "xyz"[k], x);
        }
    return ELSA_OK;
}

/* The float next to f towards -inf (f finite or +inf) and towards +inf (f
 * finite or -inf), by its bits: one ulp in the direction of the sign. */
static inline float float_below(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    if (f == 0)
        u = 0x80000001u; /* -0 and +0: the negative denormal nearest 0 */
    else
        u += f > 0 ? (uint32_t)-1 : 1u;
    memcpy(&f, &u, sizeof f);
    return f;
}

static inline float float_above(float f)
{
    return -float_below(-f);
}

/* The largest float <= x and the smallest float >= x (x finite). */
static inline float float_down(double x)
{
    float f = (float)x;
    return (double)f > x ? float_below(f) : f;
}

static inline float float_up(double x)
{
    float f = (float)x;
    return (double)f < x ? float_above(f) : f;
}

static inline double min3(double a, double b, double c)
{
    double m = a < b ? a : b;
    return m < c ? m : c;
}

static inline double max3(double a, double b, double c)
{
    double m = a > b ? a : b;
    return m > c ? m : c;
}

/* Flags every degenerate face and lists the others as items, in face
 * order (so X is read in the mesh's own order, once). */
static void prepare_faces(elsa_intersector *s, const double *X)
{
    const elsa_topology *t = s->t;
    int32_t n = 0;
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *A = t->faces + 3 * (size_t)f;
        if (face_degenerate(A, X)) {
            s->flags[f] = ELSA_INTERSECT_DEGENERATE;
            continue;
        }
        s->flags[f] = 0;
        const double *a = X + 3 * (size_t)A[0], *b = X + 3 * (size_t)A[1],
                     *c = X + 3 * (size_t)A[2];
        struct face_item *item = s->items + n++;
        item->face = f;
        for (int k = 0; k < 3; k++) {
            item->corner[k] = A[k];
            item->lo[k] = float_down(min3(a[k], b[k], c[k]));
            item->hi[k] = float_up(max3(a[k], b[k], c[k]));
        }
    }
    s->n = n;
}

/* ---- building the tree -------------------------------------------------- */

/* The 10 low bits of x spread to every third bit. */
static inline uint32_t spread_bits(uint32_t x)
{
    x &= 0x3ff;
    x = (x | (x << 16)) & 0x030000ff;
    x = (x | (x << 8)) & 0x0300f00f;
    x = (x | (x << 4)) & 0x030c30c3;
    x = (x | (x << 2)) & 0x09249249;
    return x;
}

/* The keys of the items: the Morton code of the box centre, 10 bits per
 * axis of the cube around the centres (one scale for all axes, so that a
 * long axis gets more of the leading bits), above the item's index. */
static void morton_keys(elsa_intersector *s)
{
    const int32_t n = s->n;
    double mn[3], mx[3];
    for (int k = 0; k < 3; k++) {
        mn[k] = INFINITY;
        mx[k] = -INFINITY;
    }
    for (int32_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double c = 0.5 * s->items[i].lo[k] + 0.5 * s->items[i].hi[k];
            mn[k] = c < mn[k] ? c : mn[k];
            mx[k] = c > mx[k] ? c : mx[k];
        }
    double extent = 0;
    for (int k = 0; k < 3; k++)
        extent = mx[k] - mn[k] > extent ? mx[k] - mn[k] : extent;
    const double scale = extent > 0 ? 1023.0 / extent : 0.0; /* 0 also for an infinite box */
    for (int32_t i = 0; i < n; i++) {
        uint32_t code = 0;
        for (int k = 0; k < 3; k++) {
            double c = 0.5 * s->items[i].lo[k] + 0.5 * s->items[i].hi[k];
            double q = (c - mn[k]) * scale;
            q = q >= 0 ? (q <= 1023 ? q : 1023) : 0; /* NaN from inf - inf too */
            code |= spread_bits((uint32_t)q) << (2 - k);
        }
        s->key[i] = (uint64_t)code << 32 | (uint32_t)i;
    }
}

/* Sorts the keys by code: least significant digit first, three stable
 * passes of 10 bits between the two buffers. */
static void sort_keys(elsa_intersector *s)
{
    for (int pass = 0; pass < 3; pass++) {
        int32_t start[1025] = {0};
        const int shift = 32 + 10 * pass;
        for (int32_t i = 0; i < s->n; i++)
            start[((s->key[i] >> shift) & 0x3ff) + 1]++;
        for (int d = 0; d < 1024; d++)
            start[d + 1] += start[d];
        for (int32_t i = 0; i < s->n; i++)
            s->key2[start[(s->key[i] >> shift) & 0x3ff]++] = s->key[i];
        uint64_t *key = s->key;
        s->key = s->key2;
        s->key2 = key;
    }
}

/* Slot i takes the item of key i: its face, corners and box. */
static void fill_slot(elsa_intersector *s, int32_t i)
{
    const struct face_item *item = s->items + (uint32_t)s->key[i];
    int32_t *corner = s->corner + 3 * (size_t)i;
    s->slot_face[i] = item->face;
    for (int k = 0; k < 3; k++) {
        corner[k] = item->corner[k];
        s->lo[k][i] = item->lo[k];
        s->hi[k][i] = item->hi[k];
    }
}

static void leaf_box(elsa_intersector *s, int32_t node)
{
    int32_t lo = s->node_first[node], hi = lo + s->node_count[node];
    for (int32_t i = lo; i < hi; i++)
        fill_slot(s, i);
    for (int k = 0; k < 3; k++) {
        float a = s->lo[k][lo], b = s->hi[k][lo];
        for (int32_t i = lo + 1; i < hi; i++) {
            a = s->lo[k][i] < a ? s->lo[k][i] : a;
            b = s->hi[k][i] > b ? s->hi[k][i] : b;
        }
        s->node_lo[k][node] = a;
        s->node_hi[k][node] = b;
    }
}

/* Where keys lo .. hi - 1 (sorted) split: at the first code with the
 * highest bit in which the first and last codes differ, the middle of the
 * cell they share; by count when all their codes are equal. */
static int32_t split_point(const uint64_t *key, int32_t lo, int32_t hi)
{
    uint32_t differ = (uint32_t)((key[lo] ^ key[hi - 1]) >> 32);
    if (!differ)
        return lo + (hi - lo) / 2;
    uint64_t bit = (uint64_t)1 << (63 - __builtin_clz(differ));
    int32_t a = lo, b = hi - 1; /* key[a] lacks the bit, key[b] has it */
    while (b - a > 1) {
        int32_t m = a + (b - a) / 2;
        if (key[m] & bit)
            b = m;
        else
            a = m;
    }
    return b;
}

/* The number of nodes build makes over keys lo .. hi - 1. */
static int32_t count_nodes(const uint64_t *key, int32_t lo, int32_t hi)
{
    if (hi - lo <= LEAF_SIZE)
        return 1;
    int32_t mid = split_point(key, lo, hi);
    return 1 + count_nodes(key, lo, mid) + count_nodes(key, mid, hi);
}

/* Builds the subtree over items lo .. hi - 1 (hi > lo); returns its root.
 * Each split takes one of the 30 code bits or halves a run of equal codes,
 * so the depth stays below 30 + log2(n) + 1. */
static int32_t build(elsa_intersector *s, int32_t lo, int32_t hi)
{
    int32_t node = s->n_nodes++;
    s->node_first[node] = lo;
    s->node_count[node] = hi - lo;
    if (hi - lo <= LEAF_SIZE) {
        s->node_right[node] = -1;
        leaf_box(s, node);
        return node;
    }
    int32_t mid = split_point(s->key, lo, hi);
    int32_t left = build(s, lo, mid), right = build(s, mid, hi);
    s->node_right[node] = right;
    for (int k = 0; k < 3; k++) {
        float a = s->node_lo[k][left], b = s->node_lo[k][right];
        float c = s->node_hi[k][left], d = s->node_hi[k][right];
        s->node_lo[k][node] = a < b ? a : b;
        s->node_hi[k][node] = c > d ? c : d;
    }
    return node;
}

/* ---- traversal ---------------------------------------------------------- */

struct scan {
    elsa_intersector *s;
    elsa_context *ctx;
    const double *X;
    int64_t candidates;
    int status;
};

static void record_pair(struct scan *sc, int32_t f, int32_t g)
{
    elsa_intersector *s = sc->s;
    s->flags[f] |= ELSA_INTERSECT_PAIR;
    s->flags[g] |= ELSA_INTERSECT_PAIR;
    if (s->n_pairs == s->pair_capacity) {
        int32_t *p = elsa_realloc(sc->ctx, s->pairs, 4 * (size_t)s->pair_capacity, sizeof *p);
        if (!p) {
            sc->status = ELSA_ENOMEM;
            return;
        }
        s->pairs = p;
        s->pair_capacity *= 2;
    }
    s->pairs[2 * s->n_pairs] = f < g ? f : g;
    s->pairs[2 * s->n_pairs + 1] = f < g ? g : f;
    s->n_pairs++;
}

static inline int boxes_overlap(const float *const lo[3], const float *const hi[3], int32_t i,
                                const float *const lo2[3], const float *const hi2[3], int32_t j)
{
    /* & rather than &&: one unpredictable branch per test instead of six */
    return (lo[0][i] <= hi2[0][j]) & (lo2[0][j] <= hi[0][i]) & (lo[1][i] <= hi2[1][j]) &
           (lo2[1][j] <= hi[1][i]) & (lo[2][i] <= hi2[2][j]) & (lo2[2][j] <= hi[2][i]);
}

static void candidate(struct scan *sc, int32_t i, int32_t j)
{
    const elsa_intersector *s = sc->s;
    sc->candidates++;
    if (pair_intersect(s->corner + 3 * (size_t)i, s->corner + 3 * (size_t)j, sc->X))
        record_pair(sc, s->slot_face[i], s->slot_face[j]);
}

/* Bit j set when the box of slot i overlaps that of slot first + j, for
 * j < LEAF_SIZE (the box arrays hold LEAF_SIZE slots beyond the last face,
 * so the loads stay inside; callers mask the bits of the faces they want). */
static inline unsigned leaf_overlaps(const elsa_intersector *s, int32_t i, int32_t first)
{
#if defined(__SSE2__) && LEAF_SIZE == 8
    __m128 m0 = _mm_castsi128_ps(_mm_set1_epi32(-1)), m1 = m0;
    for (int k = 0; k < 3; k++) {
        __m128 lo_i = _mm_set1_ps(s->lo[k][i]), hi_i = _mm_set1_ps(s->hi[k][i]);
        const float *lo = s->lo[k] + first, *hi = s->hi[k] + first;
        m0 = _mm_and_ps(m0, _mm_and_ps(_mm_cmple_ps(lo_i, _mm_loadu_ps(hi)),
                                       _mm_cmple_ps(_mm_loadu_ps(lo), hi_i)));
        m1 = _mm_and_ps(m1, _mm_and_ps(_mm_cmple_ps(lo_i, _mm_loadu_ps(hi + 4)),
                                       _mm_cmple_ps(_mm_loadu_ps(lo + 4), hi_i)));
    }
    return (unsigned)_mm_movemask_ps(m0) | (unsigned)_mm_movemask_ps(m1) << 4;
#else
    const float *const *lo = (const float *const *)s->lo, *const *hi = (const float *const *)s->hi;
    unsigned hits = 0;
    for (int32_t j = 0; j < LEAF_SIZE; j++)
        hits |= (unsigned)boxes_overlap(lo, hi, i, lo, hi, first + j) << j;
    return hits;
#endif
}

/* Slot i against the slots first + j for the set bits j of hits. */
static inline void candidates_of(struct scan *sc, int32_t i, int32_t first, unsigned hits)
{
    while (hits) {
        candidate(sc, i, first + __builtin_ctz(hits));
        hits &= hits - 1;
    }
}

/* Faces of one leaf against each other (face i against those after it). */
static void leaf_self(struct scan *sc, int32_t node)
{
    const elsa_intersector *s = sc->s;
    int32_t first = s->node_first[node], n = s->node_count[node];
    for (int32_t i = 0; i + 1 < n; i++) {
        unsigned later = ((1u << n) - 1) & ~((2u << i) - 1);
        candidates_of(sc, first + i, first, leaf_overlaps(s, first + i, first) & later);
    }
}

/* Faces of leaf a against those of leaf b. */
static void leaf_pair(struct scan *sc, int32_t a, int32_t b)
{
    const elsa_intersector *s = sc->s;
    int32_t fa = s->node_first[a], ea = fa + s->node_count[a];
    int32_t fb = s->node_first[b];
    unsigned mask = (1u << s->node_count[b]) - 1;
    for (int32_t i = fa; i < ea; i++)
        candidates_of(sc, i, fb, leaf_overlaps(s, i, fb) & mask);
}

/* Every pair of overlapping face boxes, each once: the tree against itself,
 * depth first on an explicit stack of node pairs (a node with itself: its
 * children with themselves and with each other; two nodes whose boxes
 * overlap: the larger one's children against the other). */
static void traverse(struct scan *sc)
{
    const elsa_intersector *s = sc->s;
    const float *const *nlo = (const float *const *)s->node_lo;
    const float *const *nhi = (const float *const *)s->node_hi;
    int32_t stack[STACK_SIZE][2];
    int top = 0;
    stack[top][0] = stack[top][1] = 0;
    top++;
    while (top > 0 && sc->status == ELSA_OK) {
        top--;
        int32_t a = stack[top][0], b = stack[top][1];
        int leaf_a = s->node_right[a] < 0, leaf_b = s->node_right[b] < 0;
        if (a == b) {
            if (leaf_a) {
                leaf_self(sc, a);
                continue;
            }
            int32_t l = a + 1, r = s->node_right[a];
            int32_t next[3][2] = {{l, r}, {r, r}, {l, l}};
            memcpy(stack[top], next, sizeof next);
            top += 3;
        } else if (boxes_overlap(nlo, nhi, a, nlo, nhi, b)) {
            if (leaf_a && leaf_b) {
                leaf_pair(sc, a, b);
                continue;
            }
            if (leaf_b || (!leaf_a && s->node_count[a] >= s->node_count[b])) {
                int32_t next[2][2] = {{a + 1, b}, {s->node_right[a], b}};
                memcpy(stack[top], next, sizeof next);
            } else {
                int32_t next[2][2] = {{a, b + 1}, {a, s->node_right[b]}};
                memcpy(stack[top], next, sizeof next);
            }
            top += 2;
        }
    }
}

/* ---- the calls ---------------------------------------------------------- */

static int compare_pairs(const void *x, const void *y)
{
    const int32_t *p = x, *q = y;
    if (p[0] != q[0])
        return p[0] < q[0] ? -1 : 1;
    return (p[1] > q[1]) - (p[1] < q[1]);
}

static void fill_report(const elsa_intersector *s, int64_t candidates, double t0,
                        uint8_t *face_flags, elsa_intersect_report *report)
{
    const int32_t F = s->t->F;
    if (face_flags)
        memcpy(face_flags, s->flags, (size_t)F);
    if (!report)
        return;
    int32_t faces = 0;
    for (int32_t f = 0; f < F; f++)
        faces += (s->flags[f] & ELSA_INTERSECT_PAIR) != 0;
    report->pairs = s->n_pairs;
    report->faces = faces;
    report->degenerate = F - s->n;
    report->candidates = candidates;
    report->seconds = elsa_now() - t0;
}

int elsa_intersector_self_intersections(elsa_context *ctx, elsa_intersector *it,
                                        const double *X, uint8_t *face_flags,
                                        elsa_intersect_report *report)
{
    double t0 = elsa_now();
    if (!it || !X)
        return elsa_error(ctx, ELSA_EUSAGE, "self-intersections: NULL intersector or positions");
    it->n_pairs = 0;
    int rc = check_positions(ctx, it->t->V, X);
    if (rc)
        return rc;
    prepare_faces(it, X);
    struct scan sc = {it, ctx, X, 0, ELSA_OK};
    it->n_nodes = 0;
    if (it->n > 0) {
        morton_keys(it);
        sort_keys(it);
        if ((rc = grow_nodes(ctx, it, count_nodes(it->key, 0, it->n))))
            return rc;
        build(it, 0, it->n);
        traverse(&sc);
    }
    if (sc.status) {
        it->n_pairs = 0;
        return sc.status;
    }
    qsort(it->pairs, (size_t)it->n_pairs, 2 * sizeof(int32_t), compare_pairs);
    fill_report(it, sc.candidates, t0, face_flags, report);
    return ELSA_OK;
}

int elsa_mesh_self_intersections(elsa_context *ctx, const elsa_topology *t, const double *X,
                                 uint8_t *face_flags, elsa_intersect_report *report)
{
    double t0 = elsa_now();
    if (!t || !X)
        return elsa_error(ctx, ELSA_EUSAGE, "self-intersections: NULL topology or positions");
    elsa_intersector *it = NULL;
    int rc = elsa_intersector_alloc(ctx, t, &it);
    if (!rc)
        rc = elsa_intersector_self_intersections(ctx, it, X, face_flags, report);
    if (!rc && report)
        report->seconds = elsa_now() - t0;
    elsa_intersector_free(&it);
    return rc;
}
