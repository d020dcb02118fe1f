/* elsa io: the PLY scanner (ASCII and binary). */
#include "io/mesh_file_internal.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace elsa_io
{

static PT ply_type(const char *b, const char *e)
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

static size_t pt_size(PT t)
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

static bool pt_integer(PT t)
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

/* A PLY header: the format and the elements with their properties. */
struct PlyHeader {
    int fmt = -1; /* 0 ascii, 1 little endian, 2 big endian */
    std::vector<PlyElem> els;
    int iv = -1, iface = -1; /* the vertex and face elements */
};

/* The header lines after "ply", up to end_header. */
static int ply_header(const Ctx &c, Lines &L, PlyHeader &h)
{
    const char *b = nullptr, *e = nullptr, *tb = nullptr, *te = nullptr;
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
            h.fmt = token_is(tb, te, "ascii")                  ? 0
                    : token_is(tb, te, "binary_little_endian") ? 1
                    : token_is(tb, te, "binary_big_endian")    ? 2
                                                               : -2;
            if (h.fmt == -2)
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: unknown format '%s'%s",
                            Quote(tb, te).s, At(L.line).s);
        } else if (token_is(tb, te, "element")) {
            PlyElem el;
            const char *nb = nullptr, *ne = nullptr;
            if (!t.next(nb, ne) || !t.next(tb, te) || !parse_int(tb, te, el.count) || el.count < 0)
                return fail(c.ctx, c.path, ELSA_EINPUT, "header: bad element line%s", At(L.line).s);
            el.name.assign(nb, ne);
            h.els.push_back(el);
        } else if (token_is(tb, te, "property")) {
            if (h.els.empty())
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
            h.els.back().props.push_back(pr);
        } else {
            return fail(c.ctx, c.path, ELSA_EINPUT, "header: unknown line '%s'%s", Quote(b, e).s,
                        At(L.line).s);
        }
    }
    if (!ended)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: file ends before 'end_header'");
    if (h.fmt < 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: no format line");
    return ELSA_OK;
}

/* The vertex element (with x, y, z) and the face element (with an integer
 * vertex_indices list) of h, the first of each name. */
static int ply_roles(const Ctx &c, PlyHeader &h)
{
    for (int i = 0; i < (int)h.els.size(); i++) {
        PlyElem &el = h.els[(size_t)i];
        if (el.name == "vertex" && h.iv < 0) {
            h.iv = i;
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
        } else if (el.name == "face" && h.iface < 0) {
            h.iface = i;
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
    if (h.iv < 0)
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: no vertex element");
    return ELSA_OK;
}

/* The ASCII body: an item per line, V vertices. */
static int ply_ascii(const Ctx &c, Lines &L, const PlyHeader &h, int32_t V, Scan &s)
{
    const char *b = nullptr, *e = nullptr, *tb = nullptr, *te = nullptr;
    for (int i = 0; i < (int)h.els.size(); i++) {
        const PlyElem &el = h.els[(size_t)i];
        const bool isv = i == h.iv, isf = i == h.iface;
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

/* The binary body b0..e0, V vertices. */
static int ply_binary(const Ctx &c, const char *b0, const char *e0, const PlyHeader &h, int32_t V,
                      Scan &s)
{
    const bool swap = (h.fmt == 1) != host_little_endian();
    const unsigned char *p = reinterpret_cast<const unsigned char *>(b0);
    const unsigned char *end = reinterpret_cast<const unsigned char *>(e0);
    for (int i = 0; i < (int)h.els.size(); i++) {
        const PlyElem &el = h.els[(size_t)i];
        const bool isv = i == h.iv, isf = i == h.iface;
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

int scan_ply(const Ctx &c, const char *b0, const char *e0, Scan &s)
{
    Lines L(b0, e0, false);
    const char *b = nullptr, *e = nullptr;
    if (!L.next(b, e) || !token_is(b, e, "ply"))
        return fail(c.ctx, c.path, ELSA_EINPUT, "header: first line is not 'ply'");
    PlyHeader h;
    int rc = ply_header(c, L, h);
    if (!rc)
        rc = ply_roles(c, h);
    if (rc)
        return rc;
    const int32_t V = (int32_t)h.els[(size_t)h.iv].count;
    const size_t room = (size_t)(e0 - b0) / 4 + 1;
    s.X.reserve(3 * std::min((size_t)V, room));
    if (h.iface >= 0)
        s.start.reserve(std::min((size_t)h.els[(size_t)h.iface].count, room) + 1);
    if (h.fmt == 0)
        return ply_ascii(c, L, h, V, s);
    return ply_binary(c, L.p, e0, h, V, s);
}

} // namespace elsa_io
