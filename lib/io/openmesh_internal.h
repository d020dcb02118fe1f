/* elsa io internals: the OpenMesh cross-check (openmesh_check.cpp).  C++,
 * not installed. */
#ifndef ELSA_IO_OPENMESH_INTERNAL_H
#define ELSA_IO_OPENMESH_INTERNAL_H

#include "io/mesh_file_internal.h"

/* OpenMesh's PropertyT<Vec3d>::push_back() copies a default-constructed
 * (uninitialised) VectorT, which GCC 12 flags at -O2 where the template is
 * instantiated; the value is overwritten by add_vertex at once. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <mutex>
#include <sstream>
#include <string>

namespace elsa_io
{

struct Traits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
typedef OpenMesh::PolyMesh_ArrayKernelT<Traits> OMesh;

/* The one process-wide lock of every OpenMesh call (mesh_file.cpp, Threads). */
std::mutex &om_mutex();

/* Points omerr/omlog/omout at string buffers for its lifetime (the caller
 * holds om_mutex) by swapping the streams' rdbuf(), and restores them.
 * Swapping, not mostream::connect/disconnect: OpenMesh 9's disconnect()
 * forgets the multiplex_target that connect() allocated (mostream.hh), so a
 * connect/disconnect pair per call leaks 16 bytes each time; and std::cerr
 * itself is never touched. */
class Capture
{
  public:
    Capture()
    {
        err_old_ = omerr().rdbuf(&err_);
        log_old_ = omlog().rdbuf(&log_);
        out_old_ = omout().rdbuf(&log_);
    }
    Capture(const Capture &) = delete;
    Capture &operator=(const Capture &) = delete;
    ~Capture() { release(); }

    void release()
    {
        if (released_)
            return;
        released_ = true;
        omerr().flush();
        omlog().flush();
        omout().flush();
        omerr().rdbuf(err_old_);
        omlog().rdbuf(log_old_);
        omout().rdbuf(out_old_);
    }

    /* The first complaint line (omerr, then omlog/omout when with_log), ""
     * when none.  Missing-material warnings of the OBJ reader are not
     * complaints about the geometry and are ignored. */
    std::string first(bool with_log) const
    {
        std::string s = first_of(err_.str(), false);
        if (s.empty() && with_log)
            s = first_of(log_.str(), false);
        return s;
    }

    /* The same, skipping OpenMesh's complaints about a face it could not
     * link into the mesh (add_face: complex vertex, complex edge, patch
     * re-linking failed), which a read with keep_defects expects. */
    std::string first_besides_add_face(bool with_log) const
    {
        std::string s = first_of(err_.str(), true);
        if (s.empty() && with_log)
            s = first_of(log_.str(), true);
        return s;
    }

  private:
    static std::string first_of(const std::string &text, bool skip_add_face)
    {
        std::istringstream in(text);
        std::string line;
        while (std::getline(in, line)) {
            size_t b = line.find_first_not_of(" \t\r");
            if (b == std::string::npos)
                continue;
            size_t e = line.find_last_not_of(" \t\r");
            line = line.substr(b, e - b + 1);
            if (line.compare(0, 17, "Warning! Material") == 0)
                continue;
            if (skip_add_face && (line == "PolyMeshT::add_face: complex vertex" ||
                                  line == "PolyMeshT::add_face: complex edge" ||
                                  line == "PolyMeshT::add_face: patch re-linking failed"))
                continue;
            return line;
        }
        return std::string();
    }

    std::stringbuf err_, log_;
    std::streambuf *err_old_ = nullptr, *log_old_ = nullptr, *out_old_ = nullptr;
    bool released_ = false;
};

struct OmResult {
    OMesh mesh;
    bool ok = false;
    std::string complaint;
};

/* OpenMesh's reading of path; with keep_defects its complaints about faces
 * it could not link are not counted. */
void om_read(const char *path, bool keep_defects, OmResult &r);
/* " (OpenMesh: <complaint>)", "" when none. */
std::string om_suffix(const std::string &complaint);
/* The message of elsa_topology_alloc on the file's triangles, prefixed with
 * the path, when OpenMesh had to duplicate vertices. */
int duplication_error(const Ctx &c, int32_t V, const std::vector<int32_t> &tris,
                      const std::vector<int32_t> &dup_of, size_t n_dup,
                      const std::string &complaint);
/* Equal to float precision. */
bool close_to_float(double om, double file);
/* OBJ/OFF/PLY: OpenMesh's reading must be the scan's.  With keep_defects,
 * a face may come back on copies of its vertices (om_face_on_copies). */
int om_compare(const Ctx &c, const Scan &s, const OmResult &r, const std::vector<int32_t> &tris,
               bool keep_defects);

} // namespace elsa_io

#endif
