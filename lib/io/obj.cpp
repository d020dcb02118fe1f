/* elsa io: the OBJ scanner. */
#include "io/mesh_file_internal.h"

#include <cstring>

namespace elsa_io
{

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

} // namespace elsa_io
