/* elsa io: the writers (OBJ, OFF, PLY here; STL by OpenMesh). */
#include "io/mesh_file_internal.h"
#include "io/openmesh_internal.h"

#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace elsa_io
{

/* A temporary file ".<stem>.XXXXXX.<ext>" beside path, removed on
 * destruction unless committed. */
class TempFile
{
  public:
    std::string name;
    int fd = -1;

    int create(const Ctx &c)
    {
        std::string p(c.path);
        size_t slash = p.rfind('/');
        std::string dir = slash == std::string::npos ? std::string() : p.substr(0, slash + 1);
        std::string base = slash == std::string::npos ? p : p.substr(slash + 1);
        size_t dot = base.rfind('.');
        std::string stem = base.substr(0, dot), ext = base.substr(dot);
        mode_t mode = 0666;
        struct stat st;
        if (stat(c.path, &st) == 0 && S_ISREG(st.st_mode))
            mode = st.st_mode & 07777;
        static const char alphabet[] =
            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
        int err = 0;
        for (int attempt = 0; attempt < 100; attempt++) {
            unsigned char rnd[6];
            if (getrandom(rnd, sizeof rnd, 0) != (ssize_t)sizeof rnd) {
                struct timespec ts;
                clock_gettime(CLOCK_REALTIME, &ts);
                uint64_t z = (uint64_t)ts.tv_nsec ^ ((uint64_t)getpid() << 32) ^
                             (uint64_t)attempt * 0x9e3779b97f4a7c15ULL;
                for (int i = 0; i < 6; i++, z >>= 8)
                    rnd[i] = (unsigned char)z;
            }
            std::string suffix;
            for (unsigned char r : rnd)
                suffix += alphabet[r % 62];
            name = dir + "." + stem + "." + suffix + ext;
            fd = open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
            if (fd >= 0) {
                if (mode != 0666)
                    (void)fchmod(fd, mode);
                return ELSA_OK;
            }
            err = errno;
            if (err != EEXIST)
                break;
        }
        name.clear();
        return fail(c.ctx, c.path, ELSA_EIO, "cannot create a temporary file in %s: %s",
                    dir.empty() ? "." : dir.c_str(), std::strerror(err));
    }

    int write_all(const Ctx &c, const std::string &data)
    {
        const char *p = data.data();
        size_t left = data.size();
        while (left > 0) {
            ssize_t w = ::write(fd, p, left);
            if (w < 0) {
                if (errno == EINTR)
                    continue;
                return fail(c.ctx, c.path, ELSA_EIO, "cannot write %s: %s", name.c_str(),
                            std::strerror(errno));
            }
            p += w;
            left -= (size_t)w;
        }
        return ELSA_OK;
    }

    int close_fd(const Ctx &c, bool sync)
    {
        int rc = ELSA_OK;
        if (fd >= 0) {
            if (sync && fsync(fd) != 0)
                rc = fail(c.ctx, c.path, ELSA_EIO, "cannot sync %s: %s", name.c_str(),
                          std::strerror(errno));
            if (::close(fd) != 0 && !rc)
                rc = fail(c.ctx, c.path, ELSA_EIO, "cannot close %s: %s", name.c_str(),
                          std::strerror(errno));
            fd = -1;
        }
        return rc;
    }

    int commit(const Ctx &c)
    {
        if (std::rename(name.c_str(), c.path) != 0)
            return fail(c.ctx, c.path, ELSA_EIO, "cannot rename %s to it: %s", name.c_str(),
                        std::strerror(errno));
        name.clear();
        return ELSA_OK;
    }

    ~TempFile()
    {
        if (fd >= 0)
            ::close(fd);
        if (!name.empty())
            unlink(name.c_str());
    }
};

struct NumberWriter {
    int precision;
    void put(std::string &out, double v) const
    {
        char b[64];
        std::to_chars_result r =
            precision >= 17
                ? std::to_chars(b, b + sizeof b, v)
                : std::to_chars(b, b + sizeof b, v, std::chars_format::general, precision);
        out.append(b, r.ptr);
    }
    static void put(std::string &out, long long i)
    {
        char b[24];
        std::to_chars_result r = std::to_chars(b, b + sizeof b, i);
        out.append(b, r.ptr);
    }
};

static void put_le(std::string &out, const void *p, size_t n)
{
    const unsigned char *b = static_cast<const unsigned char *>(p);
    if (host_little_endian())
        out.append(reinterpret_cast<const char *>(b), n);
    else
        for (size_t i = n; i-- > 0;)
            out.push_back((char)b[i]);
}

static std::string text_of(Format fmt, const elsa_mesh *m, const elsa_mesh_file_write_options &o)
{
    const NumberWriter nw{o.precision};
    std::string s;
    s.reserve((size_t)m->V * 3 * 20 + (size_t)m->F * 24 + 256);
    const std::string version = elsa_version();
    auto vertices = [&](const char *prefix) {
        for (int32_t v = 0; v < m->V; v++) {
            s += prefix;
            for (int k = 0; k < 3; k++) {
                if (k)
                    s += ' ';
                nw.put(s, m->X[3 * (size_t)v + (size_t)k]);
            }
            s += '\n';
        }
    };
    auto faces = [&](const char *prefix, long long base) {
        for (int32_t f = 0; f < m->F; f++) {
            s += prefix;
            for (int k = 0; k < 3; k++) {
                s += ' ';
                NumberWriter::put(s, (long long)m->faces[3 * (size_t)f + (size_t)k] + base);
            }
            s += '\n';
        }
    };
    if (fmt == Format::obj) {
        s += "# written by elsa " + version + ": " + std::to_string(m->V) + " vertices, " +
             std::to_string(m->F) + " faces\n";
        vertices("v ");
        faces("f", 1);
    } else if (fmt == Format::off) {
        s += "OFF\n" + std::to_string(m->V) + " " + std::to_string(m->F) + " 0\n";
        vertices("");
        faces("3", 0);
    } else {
        s += std::string("ply\nformat ") + (o.binary ? "binary_little_endian" : "ascii") +
             " 1.0\ncomment written by elsa " + version + "\nelement vertex " +
             std::to_string(m->V) +
             "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
             std::to_string(m->F) + "\nproperty list uchar int vertex_indices\nend_header\n";
        if (!o.binary) {
            vertices("");
            faces("3", 0);
        } else {
            for (size_t i = 0; i < 3 * (size_t)m->V; i++)
                put_le(s, &m->X[i], 8);
            for (int32_t f = 0; f < m->F; f++) {
                s += (char)3;
                for (int k = 0; k < 3; k++)
                    put_le(s, &m->faces[3 * (size_t)f + (size_t)k], 4);
            }
        }
    }
    return s;
}

static int write_stl(const Ctx &c, TempFile &tmp, const elsa_mesh *m,
                     const elsa_mesh_file_write_options &o)
{
    OMesh om;
    std::vector<OMesh::VertexHandle> vh((size_t)m->V);
    for (int32_t v = 0; v < m->V; v++)
        vh[(size_t)v] = om.add_vertex(OMesh::Point(m->X[3 * v], m->X[3 * v + 1], m->X[3 * v + 2]));
    std::lock_guard<std::mutex> lock(om_mutex());
    Capture cap;
    for (int32_t f = 0; f < m->F; f++) {
        const int32_t *t = m->faces + 3 * f;
        OMesh::FaceHandle fh = om.add_face(vh[(size_t)t[0]], vh[(size_t)t[1]], vh[(size_t)t[2]]);
        if (!fh.is_valid()) {
            cap.release();
            std::string why = cap.first(true);
            return fail(
                c.ctx, c.path, ELSA_EUSAGE,
                "face %d: OpenMesh cannot hold it (non-manifold or inconsistently oriented)%s", f,
                om_suffix(why).c_str());
        }
    }
    OpenMesh::IO::Options opt;
    if (o.binary)
        opt += OpenMesh::IO::Options::Binary;
    bool ok = OpenMesh::IO::write_mesh(om, tmp.name, opt, o.precision);
    cap.release();
    std::string why = cap.first(false);
    if (!ok || !why.empty())
        return fail(c.ctx, c.path, ELSA_EIO, "OpenMesh cannot write %s: %s", tmp.name.c_str(),
                    why.empty() ? "no reason given" : why.c_str());
    return ELSA_OK;
}

int write_impl(const Ctx &c, const elsa_mesh *m, const elsa_mesh_file_write_options &o)
{
    const Format fmt = format_of(c.path);
    if (fmt == Format::none)
        return fail(c.ctx, c.path, ELSA_EUSAGE,
                    "unknown mesh file extension (expected .obj, .off, .ply or .stl)");
    if (o.precision < 1)
        return fail(c.ctx, c.path, ELSA_EUSAGE, "precision %d is not positive", o.precision);
    if (elsa_mesh_check(c.ctx, m)) {
        std::string msg = elsa_context_message(c.ctx);
        return fail(c.ctx, c.path, ELSA_EUSAGE, "cannot write an invalid mesh: %s", msg.c_str());
    }
    if (m->F == 0)
        return fail(c.ctx, c.path, ELSA_EUSAGE, "cannot write a mesh with no faces");
    /* the reader refuses these (beyond_float), STL cannot hold them */
    for (int32_t v = 0; v < m->V; v++)
        for (int k = 0; k < 3; k++)
            if (beyond_float(m->X[3 * (size_t)v + k]))
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "vertex %d: coordinate %g " BEYOND_FLOAT "; nothing written", v,
                            m->X[3 * (size_t)v + k], (double)FLT_MAX);
    TempFile tmp;
    int rc = tmp.create(c);
    if (rc)
        return rc;
    if (fmt == Format::stl) {
        if ((rc = tmp.close_fd(c, false)) || (rc = write_stl(c, tmp, m, o)))
            return rc;
        tmp.fd = open(tmp.name.c_str(), O_RDONLY | O_CLOEXEC);
        if (tmp.fd < 0)
            return fail(c.ctx, c.path, ELSA_EIO, "cannot reopen %s: %s", tmp.name.c_str(),
                        std::strerror(errno));
    } else if ((rc = tmp.write_all(c, text_of(fmt, m, o)))) {
        return rc;
    }
    if ((rc = tmp.close_fd(c, true)))
        return rc;
    return tmp.commit(c);
}

} // namespace elsa_io
