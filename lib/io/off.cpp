/* elsa io: the OFF scanner. */
#include "io/mesh_file_internal.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace elsa_io
{

/* The 0-based face line "n i_1 ... i_n [colour ...]" of OFF. */
static int off_face(const Ctx &c, Tokens &t, int32_t f, long line, int32_t V, Scan &s)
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
/* The keyword line: [ST][C][N]OFF, 3-D, ASCII, with nothing after it. */
static int off_keyword(const Ctx &c, Lines &L)
{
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
    return ELSA_OK;
}

/* The counts line "V F [E]" into V and F. */
static int off_counts(const Ctx &c, Lines &L, int32_t &V, int32_t &F)
{
    const char *b = nullptr, *e = nullptr, *tb = nullptr, *te = nullptr;
    if (!L.next_nonempty(b, e))
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "header: file ends before the vertex and face counts");
    Tokens t(b, e);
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
    V = (int32_t)cnt[0];
    F = (int32_t)cnt[1];
    return ELSA_OK;
}

int scan_off(const Ctx &c, const char *b0, const char *e0, Scan &s)
{
    Lines L(b0, e0, true);
    const char *b = nullptr, *e = nullptr;
    int32_t V = 0, F = 0;
    int rc = off_keyword(c, L);
    if (!rc)
        rc = off_counts(c, L, V, F);
    if (rc)
        return rc;
    size_t room = (size_t)(e0 - b0) / 4 + 1;
    s.X.reserve(3 * std::min((size_t)V, room));
    for (int32_t v = 0; v < V; v++) {
        if (!L.next_nonempty(b, e))
            return fail(c.ctx, c.path, ELSA_EINPUT, "vertex %d: file ends after %d of %d vertices",
                        v, v, V);
        Tokens vt(b, e);
        double x[3];
        rc = vertex_tokens(c, vt, v, L.line, x);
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
        rc = off_face(c, ft, f, L.line, V, s);
        if (rc)
            return rc;
    }
    if (L.next_nonempty(b, e))
        return fail(c.ctx, c.path, ELSA_EINPUT,
                    "face %d: content after the %d face%s the header declares%s", F, F,
                    F == 1 ? "" : "s", At(L.line).s);
    return ELSA_OK;
}

} // namespace elsa_io
