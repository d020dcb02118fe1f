/* elsa io: strict mesh files, a C ABI over OpenMesh (the only C++ in elsa).
 *
 * Reading.  OpenMesh 9 is lenient (DESIGN.md section 7) and, as measured
 * here, converts every coordinate to float32 on the way in and on the way out
 * (its readers and writers go through Vec3f whatever the mesh's point type).
 * So a read is two independent parses of the same file that must agree:
 *
 *   1. our own scan of the file (OBJ, OFF, PLY ascii and binary, STL): header
 *      counts, every vertex and face line, exact double coordinates
 *      (std::from_chars, locale-independent), face indices in file order.
 *      Syntax, truncation, index range, non-finite coordinates and numbers
 *      beyond the float range (which OpenMesh misreads, or spins on: see
 *      beyond_float) are found here and named precisely, before OpenMesh
 *      runs; then the polygon checks (repeated vertex,
 *      polygons without triangulate, zero-length edges, duplicated faces).
 *   2. OpenMesh::IO::read_mesh into a PolyMesh (polygons as they are) with
 *      omerr/omlog/omout redirected into string streams.  Its vertex and face
 *      counts, its positions (to float precision) and its face vertex lists
 *      must equal the scan; any complaint it prints is an error.  When it
 *      duplicated vertices (non-manifold edge or vertex, inconsistent
 *      orientation) the file's faces are handed to elsa_topology_alloc for a
 *      message naming the edge or vertex.  A read with keep_defects expects
 *      such faces instead: each must come back on fresh copies of its
 *      vertices at the file's positions, and OpenMesh's complaints about
 *      them are not errors.
 *
 * The mesh returned is the scan's (exact doubles, file order); OpenMesh is
 * the cross-check.  STL is the exception: it has no shared vertices, so the
 * merged vertices, their order and the faces are OpenMesh's (float32
 * positions, which is all binary STL holds anyway).
 *
 * Writing.  OBJ, OFF and PLY are written here (shortest round-trip decimal or
 * %.<precision>g text, or little-endian doubles for binary PLY) because
 * OpenMesh would round every coordinate to float; STL (float32 by format) is
 * written by OpenMesh.  Either way into a temporary file beside the target,
 * then rename().
 *
 * Threads.  OpenMesh's omerr()/omlog()/omout() are process-wide streams (we
 * swap their stream buffers during a call) and its reader/writer singletons
 * keep per-call state in members.  Every OpenMesh call made here therefore
 * holds one process-wide mutex (om_mutex(), the only global of lib/io); the
 * scan and the OBJ/OFF/PLY writers run unlocked.  Code outside elsa that uses
 * OpenMesh in another thread during one of our calls is not serialised with
 * us; its complaints would land in our capture.  elsa cannot prevent that.
 *
 * No C++ exception leaves lib/io: every entry point here catches all
 * (std::bad_alloc -> ELSA_ENOMEM, anything else -> ELSA_EIO).
 *
 * Files.  This one is the entry (format by extension, the read pipeline, the
 * C ABI); text_scan.cpp the tokens and value checks, obj.cpp, off.cpp,
 * ply.cpp and stl.cpp a scanner each, polygons.cpp the polygon checks,
 * openmesh_check.cpp the cross-check, writers.cpp the writers.  They share
 * mesh_file_internal.h and (where OpenMesh is called) openmesh_internal.h.
 */
#include "io/mesh_file.h"
#include "io/mesh_file_internal.h"
#include "io/openmesh_internal.h"

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace elsa_io
{

static const char *extension_of(const char *path)
{
    const char *slash = std::strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    const char *dot = std::strrchr(base, '.');
    return (dot && dot != base) ? dot + 1 : nullptr;
}

static bool ext_is(const char *ext, const char *want)
{
    for (; *ext && *want; ext++, want++)
        if ((*ext | 0x20) != *want)
            return false;
    return !*ext && !*want;
}

Format format_of(const char *path)
{
    const char *e = path ? extension_of(path) : nullptr;
    if (!e)
        return Format::none;
    if (ext_is(e, "obj"))
        return Format::obj;
    if (ext_is(e, "off"))
        return Format::off;
    if (ext_is(e, "ply"))
        return Format::ply;
    if (ext_is(e, "stl"))
        return Format::stl;
    return Format::none;
}

int fail(elsa_context *ctx, const char *path, int status, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return elsa_error(ctx, status, "%s: %s", path, buf);
}

int build_mesh(elsa_context *ctx, int32_t V, const double *X, const std::vector<int32_t> &tris,
               elsa_mesh **out)
{
    elsa_mesh *m = nullptr;
    int rc = elsa_mesh_alloc(ctx, V, (int32_t)(tris.size() / 3), &m);
    if (rc)
        return rc;
    if (V)
        std::memcpy(m->X, X, sizeof(double) * 3 * (size_t)V);
    if (!tris.empty())
        std::memcpy(m->faces, tris.data(), sizeof(int32_t) * tris.size());
    *out = m;
    return ELSA_OK;
}

static int read_polygonal(const Ctx &c, Format fmt, const std::string &buf,
                          const elsa_mesh_file_read_options &o, elsa_mesh **out,
                          elsa_mesh_file_read_info *info)
{
    Scan s;
    const char *b = buf.data(), *e = buf.data() + buf.size();
    int rc = fmt == Format::obj   ? scan_obj(c, b, e, s)
             : fmt == Format::off ? scan_off(c, b, e, s)
                                  : scan_ply(c, b, e, s);
    if (rc)
        return rc;
    std::vector<int32_t> tris, tri_face;
    int32_t n_split = 0;
    const bool keep = o.keep_defects != 0;
    if ((rc = polygon_checks(c, s, o.triangulate != 0, keep, tris, tri_face, n_split)))
        return rc;
    OmResult r;
    om_read(c.path, keep, r);
    if ((rc = om_compare(c, s, r, tris, keep)))
        return rc;
    if ((rc = build_mesh(c.ctx, s.V(), s.X.data(), tris, out)))
        return rc;
    if (info) {
        info->polygons = s.F();
        info->triangulated = n_split;
    }
    return ELSA_OK;
}

/* Reads the whole file; ELSA_EIO naming the path and errno. */
static int slurp(const Ctx &c, std::string &buf)
{
    FILE *fp = std::fopen(c.path, "rb");
    if (!fp)
        return fail(c.ctx, c.path, ELSA_EIO, "cannot open: %s", std::strerror(errno));
    struct stat st;
    if (fstat(fileno(fp), &st) == 0 && S_ISDIR(st.st_mode)) {
        std::fclose(fp);
        return fail(c.ctx, c.path, ELSA_EIO, "cannot read: is a directory");
    }
    char chunk[65536];
    size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, fp)) > 0)
        buf.append(chunk, n);
    int err = std::ferror(fp) ? errno : 0;
    std::fclose(fp);
    if (err)
        return fail(c.ctx, c.path, ELSA_EIO, "cannot read: %s", std::strerror(err));
    return ELSA_OK;
}

static int read_impl(const Ctx &c, const elsa_mesh_file_read_options &o, elsa_mesh **out,
                     elsa_mesh_file_read_info *info)
{
    const Format fmt = format_of(c.path);
    if (fmt == Format::none)
        return fail(c.ctx, c.path, ELSA_EUSAGE,
                    "unknown mesh file extension (expected .obj, .off, .ply or .stl)");
    std::string buf;
    int rc = slurp(c, buf);
    if (rc)
        return rc;
    if (buf.find_first_not_of(" \t\r\n") == std::string::npos)
        return fail(c.ctx, c.path, ELSA_EINPUT, "file is empty");
    if (fmt == Format::stl)
        return read_stl(c, buf, o.keep_defects != 0, out, info);
    return read_polygonal(c, fmt, buf, o, out, info);
}

static int exception_status(elsa_context *ctx, const char *path)
{
    try {
        throw;
    } catch (const std::bad_alloc &) {
        return elsa_error(ctx, ELSA_ENOMEM, "%s: out of memory", path ? path : "(null)");
    } catch (const std::exception &e) {
        return elsa_error(ctx, ELSA_EIO, "%s: %s", path ? path : "(null)", e.what());
    } catch (...) {
        return elsa_error(ctx, ELSA_EIO, "%s: unknown C++ exception", path ? path : "(null)");
    }
}

} // namespace elsa_io

using namespace elsa_io;

/* ============================================================ C ABI */

extern "C" {

elsa_mesh_file_read_options elsa_mesh_file_read_options_default(void)
{
    elsa_mesh_file_read_options o;
    o.triangulate = 0;
    o.keep_defects = 0;
    return o;
}

elsa_mesh_file_write_options elsa_mesh_file_write_options_default(void)
{
    elsa_mesh_file_write_options o;
    o.binary = 0;
    o.precision = 17;
    return o;
}

int elsa_mesh_file_supported(const char *path)
{
    return format_of(path) != Format::none;
}

int elsa_mesh_read(elsa_context *ctx, const char *path, const elsa_mesh_file_read_options *opts,
                   elsa_mesh **out, elsa_mesh_file_read_info *info)
{
    if (!path || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_mesh_read: path and out must not be NULL");
    try {
        const elsa_mesh_file_read_options o = opts ? *opts : elsa_mesh_file_read_options_default();
        return read_impl(Ctx{ctx, path}, o, out, info);
    } catch (...) {
        return exception_status(ctx, path);
    }
}

int elsa_mesh_write(elsa_context *ctx, const char *path, const elsa_mesh *m,
                    const elsa_mesh_file_write_options *opts)
{
    if (!path || !m)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_mesh_write: path and mesh must not be NULL");
    try {
        const elsa_mesh_file_write_options o =
            opts ? *opts : elsa_mesh_file_write_options_default();
        return write_impl(Ctx{ctx, path}, m, o);
    } catch (...) {
        return exception_status(ctx, path);
    }
}

} /* extern "C" */
