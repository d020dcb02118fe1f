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
 * holds one process-wide mutex (om_mutex(), the only global of this file); the
 * scan and the OBJ/OFF/PLY writers run unlocked.  Code outside elsa that uses
 * OpenMesh in another thread during one of our calls is not serialised with
 * us; its complaints would land in our capture.  elsa cannot prevent that.
 *
 * No C++ exception leaves this file: every entry point catches all
 * (std::bad_alloc -> ELSA_ENOMEM, anything else -> ELSA_EIO).
 */
#include "io/mesh_file.h"
#include "mesh/topology.h"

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

#include <algorithm>
#include <array>
#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>
#include <new>
#include <sstream>
#include <string>
#include <system_error>
#include <unordered_map>
#include <vector>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace
{

struct Traits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
typedef OpenMesh::PolyMesh_ArrayKernelT<Traits> OMesh;

enum class Format { none, obj, off, ply, stl };

/* ---------------------------------------------------------------- paths */

const char *extension_of(const char *path)
{
    const char *slash = std::strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    const char *dot = std::strrchr(base, '.');
    return (dot && dot != base) ? dot + 1 : nullptr;
}

bool ext_is(const char *ext, const char *want)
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

/* ------------------------------------------------------------- messages */

/* Raises status with "<path>: <formatted text>". */
int fail(elsa_context *ctx, const char *path, int status, const char *fmt, ...) ELSA_PRINTF(4, 5);
int fail(elsa_context *ctx, const char *path, int status, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return elsa_error(ctx, status, "%s: %s", path, buf);
}

/* " (line N)" for text formats, "" when the line is unknown (binary). */
struct At {
    char s[40];
    explicit At(long line)
    {
        if (line > 0)
            std::snprintf(s, sizeof s, " (line %ld)", line);
        else
            s[0] = 0;
    }
};

/* A token quoted for a message, at most 40 characters. */
struct Quote {
    char s[48];
    Quote(const char *b, const char *e)
    {
        size_t n = (size_t)(e - b) > 40 ? 40 : (size_t)(e - b);
        std::memcpy(s, b, n);
        s[n] = 0;
    }
};

/* ------------------------------------------------------------ OpenMesh */

std::mutex &om_mutex()
{
    static std::mutex m;
    return m;
}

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

/* ----------------------------------------------------------- text input */

bool is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/* Lines of a buffer, without the newline and a trailing '\r'; '#' starts a
 * comment when strip_comments. */
struct Lines {
    const char *p, *end;
    bool strip_comments;
    long line = 0;

    Lines(const char *b, const char *e, bool strip) : p(b), end(e), strip_comments(strip) {}

    bool next(const char *&b, const char *&e)
    {
        if (p >= end)
            return false;
        b = p;
        const char *nl = static_cast<const char *>(std::memchr(p, '\n', (size_t)(end - p)));
        e = nl ? nl : end;
        p = nl ? nl + 1 : end;
        ++line;
        if (strip_comments) {
            const char *h = static_cast<const char *>(std::memchr(b, '#', (size_t)(e - b)));
            if (h)
                e = h;
        }
        while (e > b && is_space(e[-1]))
            --e;
        while (b < e && is_space(*b))
            ++b;
        return true;
    }

    /* The next line with content; false at the end of the buffer. */
    bool next_nonempty(const char *&b, const char *&e)
    {
        while (next(b, e))
            if (b < e)
                return true;
        return false;
    }
};

/* Whitespace-separated tokens of one line. */
struct Tokens {
    const char *p, *e;
    Tokens(const char *b, const char *end) : p(b), e(end) {}
    bool next(const char *&tb, const char *&te)
    {
        while (p < e && is_space(*p))
            ++p;
        if (p >= e)
            return false;
        tb = p;
        while (p < e && !is_space(*p))
            ++p;
        te = p;
        return true;
    }
    int count() const
    {
        Tokens t = *this;
        const char *a = nullptr, *b = nullptr;
        int n = 0;
        while (t.next(a, b))
            n++;
        return n;
    }
};

bool token_is(const char *b, const char *e, const char *word)
{
    size_t n = std::strlen(word);
    return (size_t)(e - b) == n && std::memcmp(b, word, n) == 0;
}

/* Parses the whole token as a double (decimal, "nan", "inf"), locale-free.
 * A value that overflows becomes +-inf, one that underflows 0. */
bool parse_double(const char *b, const char *e, double &v)
{
    if (b < e && *b == '+')
        ++b;
    if (b >= e)
        return false;
    auto r = std::from_chars(b, e, v);
    if (r.ptr != e)
        return false;
    if (r.ec == std::errc::result_out_of_range) {
        const char *x = b;
        while (x < e && *x != 'e' && *x != 'E')
            ++x;
        bool neg = *b == '-';
        bool tiny = x + 1 < e && x[1] == '-';
        v = tiny ? (neg ? -0.0 : 0.0) : (neg ? -HUGE_VAL : HUGE_VAL);
        return true;
    }
    return r.ec == std::errc();
}

bool parse_int(const char *b, const char *e, long long &v)
{
    if (b < e && *b == '+')
        ++b;
    if (b >= e)
        return false;
    auto r = std::from_chars(b, e, v);
    return r.ptr == e && r.ec == std::errc();
}

/* ------------------------------------------------------------- the scan */

/* What the file says, in file order. */
struct Scan {
    std::vector<double> X;         /* 3 per vertex, exact */
    std::vector<int32_t> start{0}; /* F + 1 offsets into idx */
    std::vector<int32_t> idx;      /* 0-based file vertex ids */
    std::vector<long> fline;       /* line of each face, 0 when binary */
    int32_t V() const { return (int32_t)(X.size() / 3); }
    int32_t F() const { return (int32_t)(start.size() - 1); }
};

struct Ctx {
    elsa_context *ctx;
    const char *path;
};

/* A finite coordinate OpenMesh cannot hold: it reads every coordinate as a
 * float (see the top of this file), and one beyond FLT_MAX sends its ASCII
 * PLY reader into an endless loop (measured: OpenMesh 9) and its OBJ/OFF
 * readers into complaints about the wrong element.  So the scan refuses it,
 * before OpenMesh ever sees the file. */
bool beyond_float(double x)
{
    return std::isfinite(x) && std::fabs(x) > (double)FLT_MAX;
}

#define BEYOND_FLOAT "beyond the float range OpenMesh reads (+-%.9g)"

/* The other numbers of a vertex that OpenMesh parses as floats (OFF normals,
 * colours and texture coordinates after x y z, PLY vertex properties, OBJ
 * texture coordinates): a non-finite one or one beyond FLT_MAX makes its
 * reader lose its place and then blame a later element, so they are refused
 * here too.  tb == nullptr: binary, v as read (only the range is checked; a
 * binary non-finite float is just bits to OpenMesh). */
int check_float_value(const Ctx &c, const char *elem, long long i, const char *what,
                      const char *tb, const char *te, double v, long line)
{
    if (tb && !std::isfinite(v))
        return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: non-finite %s '%s'%s", elem, i, what,
                    Quote(tb, te).s, At(line).s);
    if (!beyond_float(v))
        return ELSA_OK;
    if (tb)
        return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: %s '%s' " BEYOND_FLOAT "%s", elem, i,
                    what, Quote(tb, te).s, (double)FLT_MAX, At(line).s);
    return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: %s %g " BEYOND_FLOAT, elem, i, what, v,
                (double)FLT_MAX);
}

/* check_float_value on every remaining token of t that is a number (others
 * are left alone, as before). */
int check_rest(const Ctx &c, Tokens t, const char *elem, long long i, const char *what, long line)
{
    const char *tb = nullptr, *te = nullptr;
    double v;
    while (t.next(tb, te))
        if (parse_double(tb, te, v))
            if (int rc = check_float_value(c, elem, i, what, tb, te, v, line))
                return rc;
    return ELSA_OK;
}

int check_vertex(const Ctx &c, int32_t v, const double *x, const char *const *tok,
                 const char *const *tend, long line)
{
    for (int k = 0; k < 3; k++) {
        if (!std::isfinite(x[k])) {
            if (tok)
                return fail(c.ctx, c.path, ELSA_EINPUT, "vertex %d: non-finite coordinate '%s'%s",
                            v, Quote(tok[k], tend[k]).s, At(line).s);
            return fail(c.ctx, c.path, ELSA_EINPUT, "vertex %d: non-finite coordinate (%g)", v,
                        x[k]);
        }
        if (beyond_float(x[k])) {
            if (tok)
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "vertex %d: coordinate '%s' " BEYOND_FLOAT "%s", v,
                            Quote(tok[k], tend[k]).s, (double)FLT_MAX, At(line).s);
            return fail(c.ctx, c.path, ELSA_EINPUT, "vertex %d: coordinate %g " BEYOND_FLOAT "%s",
                        v, x[k], (double)FLT_MAX, At(line).s);
        }
    }
    return ELSA_OK;
}

/* Reads "x y z" from the first three tokens of t into x. */
int vertex_tokens(const Ctx &c, Tokens &t, int32_t v, long line, double *x)
{
    const char *tb[3], *te[3];
    int n = 0;
    for (; n < 3 && t.next(tb[n], te[n]); n++)
        if (!parse_double(tb[n], te[n], x[n]))
            return fail(c.ctx, c.path, ELSA_EINPUT, "vertex %d: bad coordinate '%s'%s", v,
                        Quote(tb[n], te[n]).s, At(line).s);
    if (n < 3)
        return fail(c.ctx, c.path, ELSA_EINPUT, "vertex %d: expected 3 coordinates, found %d%s", v,
                    n, At(line).s);
    return check_vertex(c, v, x, tb, te, line);
}

int too_many(const Ctx &c, const char *what, long long n)
{
    return fail(c.ctx, c.path, ELSA_EINPUT, "header: %lld %s is more than elsa handles (%d)", n,
                what, INT32_MAX);
}

/* OBJ: "v x y z ...", "f a b c ..." with a, a/t, a//n, a/t/n; 1-based,
 * negative = relative to the vertices defined so far; forward references
 * are allowed (as in OpenMesh).  Other statements are ignored. */
int scan_obj(const Ctx &c, const char *b0, const char *e0, Scan &s)
{
    Lines L(b0, e0, true);
    const char *b = nullptr, *e = nullptr;
    long long vt = 0; /* texture coordinates so far */
    while (L.next_nonempty(b, e)) {
        Tokens t(b, e);
        const char *kb = nullptr, *ke = nullptr;
        t.next(kb, ke);
        if (token_is(kb, ke, "v")) {
            double x[3];
            if (s.X.size() / 3 >= (size_t)INT32_MAX)
                return too_many(c, "vertices", (long long)(s.X.size() / 3) + 1);
            int rc = vertex_tokens(c, t, s.V(), L.line, x);
            if (rc)
                return rc;
            s.X.insert(s.X.end(), x, x + 3);
        } else if (token_is(kb, ke, "vt")) {
            if (int rc = check_rest(c, t, "texture coordinate", vt++, "value", L.line))
                return rc;
        } else if (token_is(kb, ke, "f")) {
            int32_t f = s.F(), n = 0;
            const char *tb = nullptr, *te = nullptr;
            while (t.next(tb, te)) {
                const char *slash =
                    static_cast<const char *>(std::memchr(tb, '/', (size_t)(te - tb)));
                long long i;
                if (!parse_int(tb, slash ? slash : te, i))
                    return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: bad vertex index '%s'%s", f,
                                Quote(tb, te).s, At(L.line).s);
                int32_t nv = s.V();
                if (i == 0)
                    return fail(c.ctx, c.path, ELSA_EINPUT,
                                "face %d: vertex index 0 is invalid (OBJ indices start at 1)%s", f,
                                At(L.line).s);
                if (i < 0) {
                    if (i < -(long long)nv)
                        return fail(c.ctx, c.path, ELSA_EINPUT,
                                    "face %d: relative vertex index %lld out of range %d..-1%s", f,
                                    i, -nv, At(L.line).s);
                    i = nv + i;
                } else {
                    if (i > INT32_MAX)
                        return fail(c.ctx, c.path, ELSA_EINPUT,
                                    "face %d: vertex index %lld out of range%s", f, i,
                                    At(L.line).s);
                    i -= 1; /* checked against V at the end */
                }
                s.idx.push_back((int32_t)i);
                n++;
            }
            if (n < 3)
                return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: %d vert%s, fewer than 3%s", f,
                            n, n == 1 ? "ex" : "ices", At(L.line).s);
            if (s.start.size() > (size_t)INT32_MAX)
                return too_many(c, "faces", (long long)s.start.size());
            s.start.push_back((int32_t)s.idx.size());
            s.fline.push_back(L.line);
        }
    }
    const int32_t V = s.V();
    for (int32_t f = 0; f < s.F(); f++)
        for (int32_t k = s.start[f]; k < s.start[f + 1]; k++)
            if (s.idx[k] >= V) {
                if (V == 0)
                    return fail(
                        c.ctx, c.path, ELSA_EINPUT,
                        "face %d: vertex index %d refers to no vertex (the file has none)%s", f,
                        s.idx[k] + 1, At(s.fline[f]).s);
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "face %d: vertex index %d out of range 1..%d%s", f, s.idx[k] + 1, V,
                            At(s.fline[f]).s);
            }
    return ELSA_OK;
}

/* The 0-based face line "n i_1 ... i_n [colour ...]" of OFF. */
int off_face(const Ctx &c, Tokens &t, int32_t f, long line, int32_t V, Scan &s)
{
    const char *tb = nullptr, *te = nullptr;
    long long n;
    if (!t.next(tb, te) || !parse_int(tb, te, n))
        return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: expected the vertex count%s", f,
                    At(line).s);
    if (n < 3)
        return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: %lld vertices, fewer than 3%s", f, n,
                    At(line).s);
    for (long long k = 0; k < n; k++) {
        long long i;
        if (!t.next(tb, te))
            return fail(c.ctx, c.path, ELSA_EINPUT,
                        "face %d: expected %lld vertex ind%s, found %lld%s", f, n,
                        n == 1 ? "ex" : "ices", k, At(line).s);
        if (!parse_int(tb, te, i))
            return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: bad vertex index '%s'%s", f,
                        Quote(tb, te).s, At(line).s);
        if (i < 0 || i >= V)
            return fail(c.ctx, c.path, ELSA_EINPUT,
                        "face %d: vertex index %lld out of range 0..%d%s", f, i, V - 1, At(line).s);
        s.idx.push_back((int32_t)i);
    }
    /* OFF allows a face colour after the indices, but OpenMesh 9's reader
     * takes those numbers for the next face and blames a later one: say so
     * here, on the right face */
    int extra = 0;
    while (t.next(tb, te))
        extra++;
    if (extra)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: %d value%s after the %lld vertex indices (a face colour?) that "
                    "OpenMesh, elsa's cross-check, misreads; remove them%s", f, extra,
                    extra == 1 ? "" : "s", n, At(line).s);
    s.start.push_back((int32_t)s.idx.size());
    s.fline.push_back(line);
    return ELSA_OK;
}

/* OFF (ASCII): [ST][C][N]OFF, counts "V F [E]" on the same or the next line,
 * V vertex lines (x y z first), F face lines, nothing after. */
int scan_off(const Ctx &c, const char *b0, const char *e0, Scan &s)
{
    Lines L(b0, e0, true);
    const char *b = nullptr, *e = nullptr, *tb = nullptr, *te = nullptr;
    if (!L.next_nonempty(b, e))
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: no 'OFF' line");
    Tokens t(b, e);
    t.next(tb, te);
    std::string kw(tb, te);
    size_t k = 0;
    if (kw.compare(0, 2, "ST") == 0)
        k += 2;
    if (k < kw.size() && kw[k] == 'C')
        k++;
    if (k < kw.size() && kw[k] == 'N')
        k++;
    if (k < kw.size() && (kw[k] == '4' || kw[k] == 'n'))
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: '%s' (not 3-D) is not supported%s",
                    Quote(tb, te).s, At(L.line).s);
    if (kw.compare(k, std::string::npos, "OFF") != 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: expected 'OFF', found '%s'%s",
                    Quote(tb, te).s, At(L.line).s);
    {
        Tokens u = t;
        if (u.next(tb, te) && token_is(tb, te, "BINARY"))
            return fail(c.ctx, c.path, ELSA_EINPUT, "header: binary OFF is not supported%s",
                        At(L.line).s);
    }
    /* OpenMesh 9, the cross-check, reads the counts from the line after the
     * keyword whatever the keyword line holds: counts beside the keyword
     * would have it read a vertex as the counts (a negative one as a huge
     * count: out of memory). */
    if (t.count() != 0)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "header: the counts share the '%s' line, but OpenMesh (elsa's cross-check) "
                    "reads them from the next line: put them on a line of their own%s",
                    kw.c_str(), At(L.line).s);
    if (!L.next_nonempty(b, e))
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "header: file ends before the vertex and face counts");
    t = Tokens(b, e);
    long long cnt[3] = {0, 0, 0};
    int n = 0;
    for (; n < 3 && t.next(tb, te); n++)
        if (!parse_int(tb, te, cnt[n]) || cnt[n] < 0)
            return fail(c.ctx, c.path, ELSA_EINPUT, "header: bad count '%s'%s", Quote(tb, te).s,
                        At(L.line).s);
    if (n < 2)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: expected vertex, face and edge counts%s",
                    At(L.line).s);
    if (cnt[0] > INT32_MAX)
        return too_many(c, "vertices", cnt[0]);
    if (cnt[1] > INT32_MAX)
        return too_many(c, "faces", cnt[1]);
    const int32_t V = (int32_t)cnt[0], F = (int32_t)cnt[1];
    size_t room = (size_t)(e0 - b0) / 4 + 1;
    s.X.reserve(3 * std::min((size_t)V, room));
    for (int32_t v = 0; v < V; v++) {
        if (!L.next_nonempty(b, e))
            return fail(c.ctx, c.path, ELSA_EINPUT, "vertex %d: file ends after %d of %d vertices",
                        v, v, V);
        Tokens vt(b, e);
        double x[3];
        int rc = vertex_tokens(c, vt, v, L.line, x);
        if (!rc)
            rc = check_rest(c, vt, "vertex", v, "value", L.line);
        if (rc)
            return rc;
        s.X.insert(s.X.end(), x, x + 3);
    }
    s.start.reserve(std::min((size_t)F, room) + 1);
    for (int32_t f = 0; f < F; f++) {
        if (!L.next_nonempty(b, e))
            return fail(c.ctx, c.path, ELSA_EINPUT, "face %d: file ends after %d of %d faces", f, f,
                        F);
        Tokens ft(b, e);
        int rc = off_face(c, ft, f, L.line, V, s);
        if (rc)
            return rc;
    }
    if (L.next_nonempty(b, e))
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: content after the %d face%s the header declares%s", F, F,
                    F == 1 ? "" : "s", At(L.line).s);
    return ELSA_OK;
}

/* ------------------------------------------------------------------ PLY */

enum class PT { bad, i8, u8, i16, u16, i32, u32, f32, f64 };

PT ply_type(const char *b, const char *e)
{
    static const struct {
        const char *name;
        PT t;
    } names[] = {
        {"char", PT::i8},   {"int8", PT::i8},     {"uchar", PT::u8},   {"uint8", PT::u8},
        {"short", PT::i16}, {"int16", PT::i16},   {"ushort", PT::u16}, {"uint16", PT::u16},
        {"int", PT::i32},   {"int32", PT::i32},   {"uint", PT::u32},   {"uint32", PT::u32},
        {"float", PT::f32}, {"float32", PT::f32}, {"double", PT::f64}, {"float64", PT::f64}};
    for (const auto &n : names)
        if (token_is(b, e, n.name))
            return n.t;
    return PT::bad;
}

size_t pt_size(PT t)
{
    switch (t) {
    case PT::i8:
    case PT::u8:
        return 1;
    case PT::i16:
    case PT::u16:
        return 2;
    case PT::i32:
    case PT::u32:
    case PT::f32:
        return 4;
    case PT::f64:
        return 8;
    default:
        return 0;
    }
}

bool pt_integer(PT t)
{
    return t != PT::f32 && t != PT::f64 && t != PT::bad;
}

/* One binary value at p (size pt_size(t)), byte-swapped when swap. */
double bin_value(const unsigned char *p, PT t, bool swap)
{
    unsigned char b[8] = {0};
    size_t n = pt_size(t);
    if (n > sizeof b) /* no PLY scalar is wider; keeps the copy provably in bounds */
        n = sizeof b;
    for (size_t i = 0; i < n; i++)
        b[i] = swap ? p[n - 1 - i] : p[i];
    switch (t) {
    case PT::i8: {
        int8_t v;
        std::memcpy(&v, b, 1);
        return v;
    }
    case PT::u8: {
        uint8_t v;
        std::memcpy(&v, b, 1);
        return v;
    }
    case PT::i16: {
        int16_t v;
        std::memcpy(&v, b, 2);
        return v;
    }
    case PT::u16: {
        uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
    }
    case PT::i32: {
        int32_t v;
        std::memcpy(&v, b, 4);
        return v;
    }
    case PT::u32: {
        uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
    }
    case PT::f32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
    }
    case PT::f64: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
    }
    default:
        return 0;
    }
}

bool host_little_endian()
{
    const uint16_t one = 1;
    unsigned char b;
    std::memcpy(&b, &one, 1);
    return b == 1;
}

struct PlyProp {
    std::string name;
    bool list = false;
    PT count_t = PT::bad, t = PT::bad;
};

struct PlyElem {
    std::string name;
    long long count = 0;
    std::vector<PlyProp> props;
    int x = -1, y = -1, z = -1, vi = -1; /* property positions of interest */
};

/* Reads one element item of PLY; on the vertex element fills x, on the face
 * element appends the polygon.  `next(kind, value)` yields the values. */
template <class Next, class Last>
int ply_item(const Ctx &c, const PlyElem &el, bool is_vertex, bool is_face, long long item,
             long line, int32_t V, Scan &s, Next next, Last last)
{
    double x[3] = {0, 0, 0};
    const char *what = is_vertex ? "vertex" : is_face ? "face" : el.name.c_str();
    for (int p = 0; p < (int)el.props.size(); p++) {
        const PlyProp &pr = el.props[(size_t)p];
        double v;
        int rc;
        if (!pr.list) {
            if ((rc = next(pr.t, v, what, item)))
                return rc;
            if (is_vertex && p != el.x && p != el.y && p != el.z &&
                (pr.t == PT::f32 || pr.t == PT::f64)) {
                std::string tok = last();
                std::string prop = "property " + pr.name + " value";
                rc = check_float_value(c, "vertex", item, prop.c_str(),
                                       tok.empty() ? nullptr : tok.c_str(),
                                       tok.c_str() + tok.size(), v, line);
                if (rc)
                    return rc;
            }
            if (is_vertex)
                for (int k = 0; k < 3; k++)
                    if (p == (k == 0 ? el.x : k == 1 ? el.y : el.z)) {
                        x[k] = v;
                        if (!std::isfinite(v) || beyond_float(v)) {
                            std::string tok = last();
                            if (!tok.empty() && !std::isfinite(v))
                                return fail(c.ctx, c.path, ELSA_EINPUT,
                                            "vertex %lld: non-finite coordinate '%s'%s", item,
                                            tok.c_str(), At(line).s);
                            if (!tok.empty())
                                return fail(c.ctx, c.path, ELSA_EINPUT,
                                            "vertex %lld: coordinate '%s' " BEYOND_FLOAT "%s",
                                            item, tok.c_str(), (double)FLT_MAX, At(line).s);
                        }
                    }
            continue;
        }
        double nd;
        if ((rc = next(pr.count_t, nd, what, item)))
            return rc;
        long long n = (long long)nd;
        if (p == el.vi) {
            if (n < 3)
                return fail(c.ctx, c.path, ELSA_EINPUT, "face %lld: %lld vertices, fewer than 3%s",
                            item, n, At(line).s);
        } else if (n < 0) {
            return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: negative list length %lld%s", what,
                        item, n, At(line).s);
        }
        for (long long k = 0; k < n; k++) {
            if ((rc = next(pr.t, v, what, item)))
                return rc;
            if (p == el.vi) {
                if (v < 0 || v >= V)
                    return fail(c.ctx, c.path, ELSA_EINPUT,
                                "face %lld: vertex index %.0f out of range 0..%d%s", item, v, V - 1,
                                At(line).s);
                s.idx.push_back((int32_t)v);
            }
        }
    }
    if (is_vertex) {
        int rc = check_vertex(c, (int32_t)item, x, nullptr, nullptr, line);
        if (rc)
            return rc;
        s.X.insert(s.X.end(), x, x + 3);
    }
    if (is_face) {
        s.start.push_back((int32_t)s.idx.size());
        s.fline.push_back(line);
    }
    return ELSA_OK;
}

int scan_ply(const Ctx &c, const char *b0, const char *e0, Scan &s)
{
    Lines L(b0, e0, false);
    const char *b = nullptr, *e = nullptr, *tb = nullptr, *te = nullptr;
    if (!L.next(b, e) || !token_is(b, e, "ply"))
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: first line is not 'ply'");
    int fmt = -1; /* 0 ascii, 1 little endian, 2 big endian */
    std::vector<PlyElem> els;
    bool ended = false;
    while (!ended && L.next(b, e)) {
        Tokens t(b, e);
        if (!t.next(tb, te))
            continue;
        if (token_is(tb, te, "comment") || token_is(tb, te, "obj_info"))
            continue;
        if (token_is(tb, te, "end_header")) {
            ended = true;
        } else if (token_is(tb, te, "format")) {
            const char *vb = nullptr, *ve = nullptr;
            if (!t.next(tb, te) || !t.next(vb, ve) || !token_is(vb, ve, "1.0"))
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: bad format line%s", At(L.line).s);
            fmt = token_is(tb, te, "ascii")                  ? 0
                  : token_is(tb, te, "binary_little_endian") ? 1
                  : token_is(tb, te, "binary_big_endian")    ? 2
                                                             : -2;
            if (fmt == -2)
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: unknown format '%s'%s",
                            Quote(tb, te).s, At(L.line).s);
        } else if (token_is(tb, te, "element")) {
            PlyElem el;
            const char *nb = nullptr, *ne = nullptr;
            if (!t.next(nb, ne) || !t.next(tb, te) || !parse_int(tb, te, el.count) || el.count < 0)
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: bad element line%s", At(L.line).s);
            el.name.assign(nb, ne);
            els.push_back(el);
        } else if (token_is(tb, te, "property")) {
            if (els.empty())
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: property before any element%s",
                            At(L.line).s);
            PlyProp pr;
            if (!t.next(tb, te))
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: bad property line%s",
                            At(L.line).s);
            if (token_is(tb, te, "list")) {
                pr.list = true;
                if (!t.next(tb, te) || !pt_integer(pr.count_t = ply_type(tb, te)) ||
                    !t.next(tb, te))
                    return fail(c.ctx, c.path, ELSA_EINPUT, "header: bad list property%s",
                                At(L.line).s);
            }
            pr.t = ply_type(tb, te);
            if (pr.t == PT::bad)
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: unknown property type '%s'%s",
                            Quote(tb, te).s, At(L.line).s);
            if (!t.next(tb, te))
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: property without a name%s",
                            At(L.line).s);
            pr.name.assign(tb, te);
            els.back().props.push_back(pr);
        } else {
            return fail(c.ctx, c.path, ELSA_EINPUT, "header: unknown line '%s'%s", Quote(b, e).s,
                        At(L.line).s);
        }
    }
    if (!ended)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: file ends before 'end_header'");
    if (fmt < 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: no format line");

    int iv = -1, iface = -1;
    for (int i = 0; i < (int)els.size(); i++) {
        PlyElem &el = els[(size_t)i];
        if (el.name == "vertex" && iv < 0) {
            iv = i;
            for (int p = 0; p < (int)el.props.size(); p++) {
                const PlyProp &pr = el.props[(size_t)p];
                if (pr.list)
                    continue;
                if (pr.name == "x")
                    el.x = p;
                else if (pr.name == "y")
                    el.y = p;
                else if (pr.name == "z")
                    el.z = p;
            }
            if (el.x < 0 || el.y < 0 || el.z < 0)
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: vertex element lacks x, y or z");
            if (el.count > INT32_MAX)
                return too_many(c, "vertices", el.count);
        } else if (el.name == "face" && iface < 0) {
            iface = i;
            for (int p = 0; p < (int)el.props.size(); p++) {
                const PlyProp &pr = el.props[(size_t)p];
                if (pr.list && (pr.name == "vertex_indices" || pr.name == "vertex_index"))
                    el.vi = p;
            }
            if (el.vi < 0)
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "header: face element has no vertex_indices list");
            if (!pt_integer(el.props[(size_t)el.vi].t))
                return fail(c.ctx, c.path, ELSA_EINPUT,
                            "header: vertex_indices must be an integer list");
            if (el.count > INT32_MAX)
                return too_many(c, "faces", el.count);
        }
    }
    if (iv < 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: no vertex element");
    const int32_t V = (int32_t)els[(size_t)iv].count;
    const size_t room = (size_t)(e0 - b0) / 4 + 1;
    s.X.reserve(3 * std::min((size_t)V, room));
    if (iface >= 0)
        s.start.reserve(std::min((size_t)els[(size_t)iface].count, room) + 1);

    if (fmt == 0) {
        for (int i = 0; i < (int)els.size(); i++) {
            const PlyElem &el = els[(size_t)i];
            const bool isv = i == iv, isf = i == iface;
            const char *what = isv ? "vertices" : isf ? "faces" : "items";
            for (long long item = 0; item < el.count; item++) {
                if (!L.next_nonempty(b, e))
                    return fail(c.ctx, c.path, ELSA_EINPUT,
                                "%s %lld: file ends after %lld of %lld %s",
                                isv   ? "vertex"
                                : isf ? "face"
                                      : el.name.c_str(),
                                item, item, el.count, what);
                Tokens t(b, e);
                const long line = L.line;
                auto next = [&](PT type, double &v, const char *elname, long long it) -> int {
                    if (!t.next(tb, te))
                        return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: too few values%s", elname,
                                    it, At(line).s);
                    long long iv64;
                    if (pt_integer(type)) {
                        if (!parse_int(tb, te, iv64))
                            return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: bad integer '%s'%s",
                                        elname, it, Quote(tb, te).s, At(line).s);
                        v = (double)iv64;
                    } else if (!parse_double(tb, te, v)) {
                        return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: bad number '%s'%s",
                                    elname, it, Quote(tb, te).s, At(line).s);
                    }
                    return ELSA_OK;
                };
                auto last = [&]() { return std::string(Quote(tb, te).s); };
                int rc = ply_item(c, el, isv, isf, item, line, V, s, next, last);
                if (rc)
                    return rc;
                if (t.next(tb, te))
                    return fail(c.ctx, c.path, ELSA_EINPUT,
                                "%s %lld: more values than the header declares%s",
                                isv   ? "vertex"
                                : isf ? "face"
                                      : el.name.c_str(),
                                item, At(line).s);
            }
        }
        if (L.next_nonempty(b, e))
            return fail(c.ctx, c.path, ELSA_EINPUT, "line %ld: content after the last element",
                        L.line);
        return ELSA_OK;
    }

    const bool swap = (fmt == 1) != host_little_endian();
    const unsigned char *p = reinterpret_cast<const unsigned char *>(L.p);
    const unsigned char *end = reinterpret_cast<const unsigned char *>(e0);
    for (int i = 0; i < (int)els.size(); i++) {
        const PlyElem &el = els[(size_t)i];
        const bool isv = i == iv, isf = i == iface;
        for (long long item = 0; item < el.count; item++) {
            bool truncated = false;
            auto next = [&](PT type, double &v, const char *, long long) -> int {
                size_t n = pt_size(type);
                if ((size_t)(end - p) < n) {
                    truncated = true;
                    return ELSA_EINPUT;
                }
                v = bin_value(p, type, swap);
                p += n;
                return ELSA_OK;
            };
            int rc = ply_item(c, el, isv, isf, item, 0, V, s, next, [] { return std::string(); });
            if (truncated)
                return fail(c.ctx, c.path, ELSA_EINPUT, "%s %lld: file ends after %lld of %lld %s",
                            isv   ? "vertex"
                            : isf ? "face"
                                  : el.name.c_str(),
                            item, item, el.count,
                            isv   ? "vertices"
                            : isf ? "faces"
                                  : "items");
            if (rc)
                return rc;
        }
    }
    if (p != end)
        return fail(c.ctx, c.path, ELSA_EINPUT, "%ld bytes after the last element",
                    (long)(end - p));
    return ELSA_OK;
}

/* ------------------------------------------------------------------ STL */

/* STL facets as the file has them: 3 corners each (exact for ASCII,
 * float32 for binary). */
struct StlScan {
    std::vector<double> corners; /* 9 per facet */
    std::vector<long> fline;
    int32_t F() const { return (int32_t)(corners.size() / 9); }
};

int stl_facet_checks(const Ctx &c, const double *x, int32_t f, long line)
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
    if (binary_fits) {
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
    if (s.F() == 0 && size >= 84)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "no faces (read as ASCII STL; as binary STL it would declare %u face%s in %llu "
                    "bytes, the file has %zu)",
                    n, n == 1 ? "" : "s", 84 + 50 * (unsigned long long)n, size);
    return ELSA_OK;
}

/* ------------------------------------------------------- polygon checks */

struct Key3 {
    uint64_t b[3];
    bool operator==(const Key3 &o) const
    {
        return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2];
    }
};
struct Key3Hash {
    size_t operator()(const Key3 &k) const
    {
        uint64_t h = 0x9e3779b97f4a7c15ULL;
        for (uint64_t v : k.b) {
            h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
            h *= 0xbf58476d1ce4e5b9ULL;
        }
        return (size_t)(h ^ (h >> 31));
    }
};
Key3 key_of(const double *x)
{
    Key3 k;
    for (int i = 0; i < 3; i++) {
        double v = x[i] == 0 ? 0.0 : x[i]; /* -0 == 0 */
        std::memcpy(&k.b[i], &v, 8);
    }
    return k;
}

bool same_point(const double *a, const double *b)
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
                        "face %d: polygon with %d vertices (--triangulate, or the read option triangulate, splits it)%s", f, n,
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

/* ----------------------------------------------------- OpenMesh checks */

struct OmResult {
    OMesh mesh;
    bool ok = false;
    std::string complaint;
};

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
bool om_face_on_copies(const OMesh &m, const Scan &s, const std::vector<int32_t> &got,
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

int read_polygonal(const Ctx &c, Format fmt, const std::string &buf, const elsa_read_options &o,
                   elsa_mesh **out, elsa_read_info *info)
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

/* STL: with keep_defects, duplicated faces are kept and the vertices
 * OpenMesh copied for faces it could not link are merged back by position
 * like every other corner. */
int read_stl(const Ctx &c, const std::string &buf, bool keep_defects, elsa_mesh **out,
             elsa_read_info *info)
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
    /* The merged vertices: OpenMesh's, minus any it duplicated (equal
     * positions), renumbered in order. */
    const int32_t Vo = (int32_t)m.n_vertices();
    std::unordered_map<Key3, int32_t, Key3Hash> first;
    first.reserve((size_t)Vo);
    std::vector<int32_t> canon((size_t)Vo);
    std::vector<double> X;
    X.reserve(3 * (size_t)Vo);
    for (int32_t v = 0; v < Vo; v++) {
        auto p = m.point(OMesh::VertexHandle(v));
        auto ins = first.emplace(key_of(p.data()), (int32_t)(X.size() / 3));
        if (ins.second)
            X.insert(X.end(), p.data(), p.data() + 3);
        canon[(size_t)v] = ins.first->second;
    }
    const int32_t V = (int32_t)(X.size() / 3);
    std::vector<int32_t> tris;
    tris.reserve(3 * (size_t)F);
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
    std::vector<int32_t> ts((size_t)F + 1);
    for (int32_t t = 0; t <= F; t++)
        ts[(size_t)t] = 3 * t;
    std::array<int32_t, 2> d = duplicated_faces(ts, tris);
    if (d[0] >= 0 && !keep_defects)
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: same vertices as face %d (duplicated face)%s", d[1], d[0],
                    At(s.fline[(size_t)d[1]]).s);
    if (V < Vo && !keep_defects) {
        /* merged vertex ids that OpenMesh split */
        std::vector<int32_t> dup_of;
        std::vector<char> seen((size_t)V, 0), split((size_t)V, 0);
        for (int32_t v = 0; v < Vo; v++) {
            int32_t cv = canon[(size_t)v];
            if (seen[(size_t)cv])
                split[(size_t)cv] = 1;
            seen[(size_t)cv] = 1;
        }
        for (int32_t v = 0; v < V; v++)
            if (split[(size_t)v])
                dup_of.push_back(v);
        return duplication_error(c, V, tris, dup_of, (size_t)(Vo - V), r.complaint);
    }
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

/* Reads the whole file; ELSA_EIO naming the path and errno. */
int slurp(const Ctx &c, std::string &buf)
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

/* ------------------------------------------------------------- writing */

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

void put_le(std::string &out, const void *p, size_t n)
{
    const unsigned char *b = static_cast<const unsigned char *>(p);
    if (host_little_endian())
        out.append(reinterpret_cast<const char *>(b), n);
    else
        for (size_t i = n; i-- > 0;)
            out.push_back((char)b[i]);
}

std::string text_of(Format fmt, const elsa_mesh *m, const elsa_write_options &o)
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

int write_stl(const Ctx &c, TempFile &tmp, const elsa_mesh *m, const elsa_write_options &o)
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

int write_impl(const Ctx &c, const elsa_mesh *m, const elsa_write_options &o)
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

int read_impl(const Ctx &c, const elsa_read_options &o, elsa_mesh **out, elsa_read_info *info)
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

int exception_status(elsa_context *ctx, const char *path)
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

} // namespace

/* ============================================================ C ABI */

extern "C" {

elsa_read_options elsa_read_options_default(void)
{
    elsa_read_options o;
    o.triangulate = 0;
    o.keep_defects = 0;
    return o;
}

elsa_write_options elsa_write_options_default(void)
{
    elsa_write_options o;
    o.binary = 0;
    o.precision = 17;
    return o;
}

int elsa_mesh_file_supported(const char *path)
{
    return format_of(path) != Format::none;
}

int elsa_mesh_read(elsa_context *ctx, const char *path, const elsa_read_options *opts,
                   elsa_mesh **out, elsa_read_info *info)
{
    if (!path || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_mesh_read: path and out must not be NULL");
    try {
        const elsa_read_options o = opts ? *opts : elsa_read_options_default();
        return read_impl(Ctx{ctx, path}, o, out, info);
    } catch (...) {
        return exception_status(ctx, path);
    }
}

int elsa_mesh_write(elsa_context *ctx, const char *path, const elsa_mesh *m,
                    const elsa_write_options *opts)
{
    if (!path || !m)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_mesh_write: path and mesh must not be NULL");
    try {
        const elsa_write_options o = opts ? *opts : elsa_write_options_default();
        return write_impl(Ctx{ctx, path}, m, o);
    } catch (...) {
        return exception_status(ctx, path);
    }
}

} /* extern "C" */
