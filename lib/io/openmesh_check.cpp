/* elsa io: the OpenMesh cross-check of a scan. */
#include "io/mesh_file_internal.h"
#include "io/openmesh_internal.h"
#include "mesh/topology.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace elsa_io
{

std::mutex &om_mutex()
{
    static std::mutex m;
    return m;
}

/* OpenMesh's reading of path; with keep_defects its complaints about faces
 * it could not link are not counted. */
void om_read(const char *path, bool keep_defects, OmResult &r)
{
    std::lock_guard<std::mutex> lock(om_mutex());
    Capture cap;
    OpenMesh::IO::Options opt;
    r.ok = OpenMesh::IO::read_mesh(r.mesh, std::string(path), opt);
    cap.release();
    r.complaint = keep_defects ? cap.first_besides_add_face(true) : cap.first(true);
}

std::string om_suffix(const std::string &complaint)
{
    return complaint.empty() ? std::string() : " (OpenMesh: " + complaint + ")";
}

/* The message of elsa_topology_alloc on the file's triangles, prefixed with
 * the path, when OpenMesh had to duplicate vertices. */
int duplication_error(const Ctx &c, int32_t V, const std::vector<int32_t> &tris,
                      const std::vector<int32_t> &dup_of, size_t n_dup,
                      const std::string &complaint)
{
    elsa_topology *t = nullptr;
    int rc = elsa_topology_alloc(c.ctx, V, (int32_t)(tris.size() / 3), tris.data(), &t);
    if (rc == ELSA_ENOMEM)
        return rc;
    if (rc) {
        std::string msg = elsa_context_message(c.ctx);
        return fail(c.ctx, c.path, rc, "%s (OpenMesh duplicated %zu vertices%s)", msg.c_str(),
                    n_dup, complaint.empty() ? "" : (": " + complaint).c_str());
    }
    elsa_topology_free(&t);
    std::string list;
    size_t shown = 0;
    for (size_t i = 0; i < dup_of.size() && shown < 8; i++, shown++)
        list += (i ? ", " : "") + std::to_string(dup_of[i]);
    if (dup_of.size() > shown)
        list += ", ...";
    return fail(c.ctx, c.path, ELSA_EINPUT,
                "vertex %d: OpenMesh duplicated %zu vertices (file vertices %s)%s although the "
                "faces form a manifold",
                dup_of.empty() ? -1 : dup_of[0], n_dup, list.c_str(), om_suffix(complaint).c_str());
}

bool close_to_float(double om, double file)
{
    return std::fabs(om - file) <= 2.4e-7 * std::fabs(file) + 1e-37;
}

/* Whether OpenMesh's face got (vertex ids) is the file's face want[0..n-1]
 * added on fresh copies of its vertices, as OpenMesh's importer adds a face
 * it cannot link: every id a vertex beyond the file's V, at the position of
 * the file's vertex (to float precision), used by no other face (copies
 * counts the uses of each extra vertex). */
static bool om_face_on_copies(const OMesh &m, const Scan &s, const std::vector<int32_t> &got,
                       const int32_t *want, int32_t n, std::vector<int32_t> &copies)
{
    const int32_t V = s.V();
    if ((int32_t)got.size() != n)
        return false;
    for (int32_t i = 0; i < n; i++) {
        if (got[(size_t)i] < V || copies[(size_t)(got[(size_t)i] - V)]++ > 0)
            return false;
        auto p = m.point(OMesh::VertexHandle(got[(size_t)i]));
        const double *x = &s.X[3 * (size_t)want[i]];
        for (int k = 0; k < 3; k++)
            if (!close_to_float(p[k], x[k]))
                return false;
    }
    return true;
}

/* OBJ/OFF/PLY: OpenMesh's reading must be the scan's.  With keep_defects,
 * a face may come back on copies of its vertices (om_face_on_copies). */
int om_compare(const Ctx &c, const Scan &s, const OmResult &r, const std::vector<int32_t> &tris,
               bool keep_defects)
{
    const OMesh &m = r.mesh;
    const int32_t V = s.V(), F = s.F();
    const size_t Vo = m.n_vertices(), Fo = m.n_faces();
    if (!r.ok)
        return fail(c.ctx, c.path, ELSA_EINPUT, "OpenMesh cannot read the file: %s",
                    r.complaint.empty() ? "no reason given" : r.complaint.c_str());
    if (Vo > (size_t)V && !keep_defects) {
        /* Map OpenMesh's extra vertices back to the file vertex at the same
         * position (the first V are the file's, in order). */
        std::unordered_map<Key3, int32_t, Key3Hash> first;
        first.reserve((size_t)V);
        for (int32_t v = 0; v < V; v++) {
            auto p = m.point(OMesh::VertexHandle(v));
            first.emplace(key_of(p.data()), v);
        }
        std::vector<int32_t> dup_of;
        for (size_t v = (size_t)V; v < Vo; v++) {
            auto p = m.point(OMesh::VertexHandle((int)v));
            auto it = first.find(key_of(p.data()));
            int32_t o = it == first.end() ? -1 : it->second;
            if (std::find(dup_of.begin(), dup_of.end(), o) == dup_of.end())
                dup_of.push_back(o);
        }
        std::sort(dup_of.begin(), dup_of.end());
        return duplication_error(c, V, tris, dup_of, Vo - (size_t)V, r.complaint);
    }
    if (Vo < (size_t)V)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "vertex %zu: OpenMesh read %zu vertices, the file has %d%s", Vo, Vo, V,
                    om_suffix(r.complaint).c_str());
    std::vector<int32_t> copies(Vo - (size_t)V, 0);
    for (int32_t v = 0; v < V; v++) {
        auto p = m.point(OMesh::VertexHandle(v));
        const double *x = &s.X[3 * (size_t)v];
        for (int k = 0; k < 3; k++)
            if (!close_to_float(p[k], x[k]))
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "vertex %d: OpenMesh read (%.9g %.9g %.9g), the file has (%.17g %.17g "
                            "%.17g)%s",
                            v, p[0], p[1], p[2], x[0], x[1], x[2], om_suffix(r.complaint).c_str());
    }
    int32_t f = 0;
    for (auto fh : m.faces()) {
        if (f >= F)
            break;
        std::vector<int32_t> got;
        for (auto vh : m.fv_range(fh))
            got.push_back(vh.idx());
        const int32_t n = s.start[f + 1] - s.start[f];
        if (((int32_t)got.size() != n ||
             !std::equal(got.begin(), got.end(), s.idx.begin() + s.start[f])) &&
            !(keep_defects && om_face_on_copies(m, s, got, s.idx.data() + s.start[f], n, copies)))
            return fail(c.ctx, c.path, ELSA_EINPUT,
                        "face %d: OpenMesh read it differently (dropped or reordered)%s%s", f,
                        At(s.fline[(size_t)f]).s, om_suffix(r.complaint).c_str());
        f++;
    }
    if (Fo != (size_t)F)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: OpenMesh read %zu faces, the file has %d%s",
                    (int32_t)std::min(Fo, (size_t)F), Fo, F, om_suffix(r.complaint).c_str());
    for (size_t v = 0; v < copies.size(); v++)
        if (copies[v] != 1)
            return fail(c.ctx, c.path, ELSA_EINPUT,
                        "vertex %zu: OpenMesh added it, but no face it could not link uses it%s",
                        (size_t)V + v, om_suffix(r.complaint).c_str());
    if (!r.complaint.empty())
        return fail(c.ctx, c.path, ELSA_EINPUT, "OpenMesh: %s", r.complaint.c_str());
    return ELSA_OK;
}

} // namespace elsa_io
