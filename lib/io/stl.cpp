/* elsa io: STL, scanned and read through OpenMesh (its merged vertices). */
#include "io/mesh_file_internal.h"
#include "io/openmesh_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

namespace elsa_io
{

static int stl_facet_checks(const Ctx &c, const double *x, int32_t f, long line)
{
    for (int k = 0; k < 9; k++)
        if (!std::isfinite(x[k]))
            return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: non-finite coordinate (%g)%s", f,
                        x[k], At(line).s);
    for (int k = 0; k < 3; k++) {
        const double *a = x + 3 * k, *b = x + 3 * ((k + 1) % 3);
        if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2])
            return fail(c.ctx, c.path, ELSA_EINPUT,
                        "face %d: zero-length edge between corners %d and %d (same position)%s", f,
                        k, (k + 1) % 3, At(line).s);
    }
    return ELSA_OK;
}

/* Binary STL: n facets of 50 bytes after the 84-byte header. */
static int stl_binary(const Ctx &c, const char *b0, uint32_t n, StlScan &s)
{
    const bool swap = !host_little_endian();
    s.corners.resize(9 * (size_t)n);
    for (uint32_t f = 0; f < n; f++) {
        const unsigned char *q =
            reinterpret_cast<const unsigned char *>(b0) + 84 + 50 * (size_t)f + 12;
        double *x = s.corners.data() + 9 * (size_t)f;
        for (int k = 0; k < 9; k++)
            x[k] = bin_value(q + 4 * k, PT::f32, swap);
        int rc = stl_facet_checks(c, x, (int32_t)f, 0);
        if (rc)
            return rc;
    }
    s.fline.assign(n, 0);
    return ELSA_OK;
}

/* ASCII STL: facet / vertex x3 / endfacet; other lines are ignored. */
static int stl_ascii(const Ctx &c, const char *b0, const char *e0, StlScan &s)
{
    Lines L(b0, e0, false);
    const char *b = nullptr, *e = nullptr, *tb = nullptr, *te = nullptr;
    int corners = -1; /* -1 outside a facet */
    long fl = 0;
    double x[9];
    while (L.next_nonempty(b, e)) {
        Tokens t(b, e);
        t.next(tb, te);
        const int32_t f = s.F();
        if (token_is(tb, te, "facet")) {
            if (corners >= 0)
                return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: 'facet' before 'endfacet'%s", f,
                            At(L.line).s);
            if (f == INT32_MAX)
                return too_many(c, "faces", (long long)f + 1);
            corners = 0;
            fl = L.line;
        } else if (token_is(tb, te, "vertex")) {
            if (corners < 0 || corners >= 3)
                return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: unexpected 'vertex'%s", f,
                            At(L.line).s);
            for (int k = 0; k < 3; k++)
                if (!t.next(tb, te) || !parse_double(tb, te, x[3 * corners + k]))
                    return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: bad vertex line%s", f,
                                At(L.line).s);
            corners++;
        } else if (token_is(tb, te, "endfacet")) {
            if (corners != 3)
                return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: %d corner%s, expected 3%s", f,
                            corners < 0 ? 0 : corners, corners == 1 ? "" : "s", At(L.line).s);
            int rc = stl_facet_checks(c, x, f, fl);
            if (rc)
                return rc;
            s.corners.insert(s.corners.end(), x, x + 9);
            s.fline.push_back(fl);
            corners = -1;
        }
    }
    if (corners >= 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: file ends inside the facet%s", s.F(),
                    At(fl).s);
    return ELSA_OK;
}

int scan_stl(const Ctx &c, const char *b0, const char *e0, StlScan &s)
{
    const size_t size = (size_t)(e0 - b0);
    uint32_t n = 0;
    if (size >= 84) {
        unsigned char q[4];
        std::memcpy(q, b0 + 80, 4);
        n = (uint32_t)q[0] | (uint32_t)q[1] << 8 | (uint32_t)q[2] << 16 | (uint32_t)q[3] << 24;
    }
    const bool binary_fits = size >= 84 && 84 + 50 * (uint64_t)n == size;
    const char *p = b0;
    while (p < e0 && (is_space(*p) || *p == '\n'))
        ++p;
    const bool ascii = !binary_fits && (size_t)(e0 - p) >= 5 && std::memcmp(p, "solid", 5) == 0;
    if (!binary_fits && !ascii) {
        if (size < 84)
            return fail(
                c.ctx, c.path, ELSA_EINPUT,
                "header: neither ASCII STL ('solid ...') nor binary STL (%zu bytes, fewer than 84)",
                size);
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "header: binary STL declares %u face%s (%llu bytes) but the file has %zu bytes",
                    n, n == 1 ? "" : "s", 84 + 50 * (unsigned long long)n, size);
    }
    if (binary_fits)
        return stl_binary(c, b0, n, s);
    int rc = stl_ascii(c, b0, e0, s);
    if (rc)
        return rc;
    if (s.F() == 0 && size >= 84)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "no faces (read as ASCII STL; as binary STL it would declare %u face%s in %llu "
                    "bytes, the file has %zu)",
                    n, n == 1 ? "" : "s", 84 + 50 * (unsigned long long)n, size);
    return ELSA_OK;
}

/* The merged vertices X of OpenMesh's reading: its own, minus any it
 * duplicated (equal positions), renumbered in order; canon maps its vertex
 * ids to them. */
static void merged_vertices(const OMesh &m, std::vector<int32_t> &canon, std::vector<double> &X)
{
    const int32_t Vo = (int32_t)m.n_vertices();
    std::unordered_map<Key3, int32_t, Key3Hash> first;
    first.reserve((size_t)Vo);
    canon.resize((size_t)Vo);
    X.reserve(3 * (size_t)Vo);
    for (int32_t v = 0; v < Vo; v++) {
        auto p = m.point(OMesh::VertexHandle(v));
        auto ins = first.emplace(key_of(p.data()), (int32_t)(X.size() / 3));
        if (ins.second)
            X.insert(X.end(), p.data(), p.data() + 3);
        canon[(size_t)v] = ins.first->second;
    }
}

/* OpenMesh's faces on the merged vertices (3 ids each into tris); each
 * corner must be the file's. */
static int stl_triangles(const Ctx &c, const StlScan &s, const OmResult &r,
                         const std::vector<int32_t> &canon, const std::vector<double> &X,
                         std::vector<int32_t> &tris)
{
    const OMesh &m = r.mesh;
    tris.reserve(3 * (size_t)s.F());
    int32_t f = 0;
    for (auto fh : m.faces()) {
        int k = 0;
        for (auto vh : m.fv_range(fh)) {
            if (k < 3) {
                int32_t v = canon[(size_t)vh.idx()];
                const double *x = &s.corners[9 * (size_t)f + 3 * (size_t)k];
                for (int d = 0; d < 3; d++)
                    if (!close_to_float(X[3 * (size_t)v + (size_t)d], x[d]))
                        return fail(c.ctx, c.path, ELSA_EINPUT,
                                    "face %d: OpenMesh read corner %d differently%s%s", f, k,
                                    At(s.fline[(size_t)f]).s, om_suffix(r.complaint).c_str());
                tris.push_back(v);
            }
            k++;
        }
        if (k != 3)
            return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: OpenMesh read %d corners%s", f, k,
                        om_suffix(r.complaint).c_str());
        f++;
    }
    return ELSA_OK;
}

/* The merged vertex ids (of V) that OpenMesh split into several. */
static std::vector<int32_t> split_vertices(const std::vector<int32_t> &canon, int32_t V)
{
    std::vector<int32_t> dup_of;
    std::vector<char> seen((size_t)V, 0), split((size_t)V, 0);
    for (int32_t cv : canon) {
        if (seen[(size_t)cv])
            split[(size_t)cv] = 1;
        seen[(size_t)cv] = 1;
    }
    for (int32_t v = 0; v < V; v++)
        if (split[(size_t)v])
            dup_of.push_back(v);
    return dup_of;
}

/* STL: with keep_defects, duplicated faces are kept and the vertices
 * OpenMesh copied for faces it could not link are merged back by position
 * like every other corner. */
int read_stl(const Ctx &c, const std::string &buf, bool keep_defects, elsa_mesh **out,
             elsa_mesh_file_read_info *info)
{
    StlScan s;
    int rc = scan_stl(c, buf.data(), buf.data() + buf.size(), s);
    if (rc)
        return rc;
    const int32_t F = s.F();
    if (F == 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "no faces");
    OmResult r;
    om_read(c.path, keep_defects, r);
    const OMesh &m = r.mesh;
    if (!r.ok)
        return fail(c.ctx, c.path, ELSA_EINPUT, "OpenMesh cannot read the file: %s",
                    r.complaint.empty() ? "no reason given" : r.complaint.c_str());
    if (m.n_faces() != (size_t)F)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: OpenMesh read %zu faces, the file has %d%s",
                    (int32_t)std::min(m.n_faces(), (size_t)F), m.n_faces(), F,
                    om_suffix(r.complaint).c_str());
    if (m.n_vertices() > (size_t)INT32_MAX)
        return too_many(c, "vertices", (long long)m.n_vertices());
    const int32_t Vo = (int32_t)m.n_vertices();
    std::vector<int32_t> canon, tris;
    std::vector<double> X;
    merged_vertices(m, canon, X);
    const int32_t V = (int32_t)(X.size() / 3);
    if ((rc = stl_triangles(c, s, r, canon, X, tris)))
        return rc;
    std::vector<int32_t> ts((size_t)F + 1);
    for (int32_t t = 0; t <= F; t++)
        ts[(size_t)t] = 3 * t;
    std::array<int32_t, 2> d = duplicated_faces(ts, tris);
    if (d[0] >= 0 && !keep_defects)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: same vertices as face %d (duplicated face)%s", d[1], d[0],
                    At(s.fline[(size_t)d[1]]).s);
    if (V < Vo && !keep_defects)
        return duplication_error(c, V, tris, split_vertices(canon, V), (size_t)(Vo - V),
                                 r.complaint);
    if (!r.complaint.empty())
        return fail(c.ctx, c.path, ELSA_EINPUT, "OpenMesh: %s", r.complaint.c_str());
    if ((rc = build_mesh(c.ctx, V, X.data(), tris, out)))
        return rc;
    if (info) {
        info->polygons = F;
        info->triangulated = 0;
    }
    return ELSA_OK;
}

} // namespace elsa_io
