/* elsa io: the polygon checks of a scan and the fan triangulation. */
#include "io/mesh_file_internal.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <vector>

namespace elsa_io
{

Key3 key_of(const double *x)
{
    Key3 k;
    for (int i = 0; i < 3; i++) {
        double v = x[i] == 0 ? 0.0 : x[i]; /* -0 == 0 */
        std::memcpy(&k.b[i], &v, 8);
    }
    return k;
}

static bool same_point(const double *a, const double *b)
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* First pair of faces (a < b, b smallest) with the same vertex set, or
 * {-1, -1}. */
std::array<int32_t, 2> duplicated_faces(const std::vector<int32_t> &start,
                                        const std::vector<int32_t> &idx)
{
    const int32_t F = (int32_t)start.size() - 1;
    std::vector<int32_t> sorted(idx);
    for (int32_t f = 0; f < F; f++)
        std::sort(sorted.begin() + start[f], sorted.begin() + start[f + 1]);
    std::vector<int32_t> order((size_t)F);
    for (int32_t f = 0; f < F; f++)
        order[(size_t)f] = f;
    auto less = [&](int32_t a, int32_t b) {
        int32_t na = start[a + 1] - start[a], nb = start[b + 1] - start[b];
        if (na != nb)
            return na < nb;
        for (int32_t k = 0; k < na; k++)
            if (sorted[(size_t)(start[a] + k)] != sorted[(size_t)(start[b] + k)])
                return sorted[(size_t)(start[a] + k)] < sorted[(size_t)(start[b] + k)];
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::array<int32_t, 2> best = {-1, -1};
    for (size_t i = 1; i < order.size(); i++) {
        int32_t a = order[i - 1], b = order[i];
        int32_t n = start[a + 1] - start[a];
        if (n != start[b + 1] - start[b] ||
            !std::equal(sorted.begin() + start[a], sorted.begin() + start[a + 1],
                        sorted.begin() + start[b]))
            continue;
        /* Within a group of equal faces the order is by face id, so the
         * group's first repeat is (its first, its second) face. */
        if (i >= 2) {
            int32_t p = order[i - 2];
            if (start[p + 1] - start[p] == n &&
                std::equal(sorted.begin() + start[p], sorted.begin() + start[p + 1],
                           sorted.begin() + start[a]))
                continue;
        }
        if (best[0] < 0 || b < best[1])
            best = {a, b};
    }
    return best;
}

/* Per-face checks of the file's polygons and the fan triangulation; tris
 * receives 3 file vertex ids per triangle, tri_face its file face.
 * Duplicated faces are refused unless keep_defects. */
int polygon_checks(const Ctx &c, const Scan &s, bool triangulate, bool keep_defects,
                   std::vector<int32_t> &tris, std::vector<int32_t> &tri_face, int32_t &n_split)
{
    const int32_t F = s.F();
    n_split = 0;
    if (F == 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "no faces");
    size_t T = 0;
    for (int32_t f = 0; f < F; f++)
        T += (size_t)(s.start[f + 1] - s.start[f] - 2);
    if (T > (size_t)INT32_MAX)
        return fail(c.ctx, c.path, ELSA_EINPUT, "%zu triangles is more than elsa handles", T);
    tris.clear();
    tris.reserve(3 * T);
    tri_face.clear();
    tri_face.reserve(T);
    for (int32_t f = 0; f < F; f++) {
        const int32_t *p = s.idx.data() + s.start[f];
        const int32_t n = s.start[f + 1] - s.start[f];
        const At at(s.fline[(size_t)f]);
        for (int32_t i = 0; i < n; i++)
            for (int32_t j = i + 1; j < n; j++)
                if (p[i] == p[j])
                    return fail(c.ctx, c.path, ELSA_EINPUT,
                                "face %d: vertex %d appears twice (degenerate face)%s", f, p[i],
                                at.s);
        if (n > 3 && !triangulate)
            return fail(c.ctx, c.path, ELSA_EINPUT,
                        "face %d: polygon with %d vertices (the read option triangulate splits it)%s", f, n,
                        at.s);
        for (int32_t i = 0; i < n; i++) {
            int32_t a = p[i], b = p[(i + 1) % n];
            if (same_point(&s.X[3 * (size_t)a], &s.X[3 * (size_t)b]))
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "face %d: zero-length edge between vertices %d and %d%s", f, a, b,
                            at.s);
        }
        for (int32_t i = 1; i + 1 < n; i++) {
            int32_t a = p[0], b = p[i + 1];
            if (i + 1 < n - 1 && same_point(&s.X[3 * (size_t)a], &s.X[3 * (size_t)b]))
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "face %d: zero-length diagonal between vertices %d and %d in its fan "
                            "triangulation%s",
                            f, a, b, at.s);
            tris.push_back(p[0]);
            tris.push_back(p[i]);
            tris.push_back(p[i + 1]);
            tri_face.push_back(f);
        }
        if (n > 3)
            n_split++;
    }
    if (keep_defects)
        return ELSA_OK;
    std::array<int32_t, 2> d = duplicated_faces(s.start, s.idx);
    if (d[0] >= 0)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: same vertices as face %d (duplicated face)%s", d[1], d[0],
                    At(s.fline[(size_t)d[1]]).s);
    if (n_split > 0) {
        std::vector<int32_t> ts((size_t)T + 1);
        for (size_t t = 0; t <= T; t++)
            ts[t] = (int32_t)(3 * t);
        d = duplicated_faces(ts, tris);
        if (d[0] >= 0) {
            int32_t fa = tri_face[(size_t)d[0]], fb = tri_face[(size_t)d[1]];
            if (fa > fb)
                std::swap(fa, fb);
            return fail(c.ctx, c.path, ELSA_EINPUT,
                        "face %d: its fan triangle (%d %d %d) repeats one of face %d (duplicated "
                        "triangle after triangulation)%s",
                        fb, tris[3 * (size_t)d[1]], tris[3 * (size_t)d[1] + 1],
                        tris[3 * (size_t)d[1] + 2], fa, At(s.fline[(size_t)fb]).s);
        }
    }
    return ELSA_OK;
}

} // namespace elsa_io
