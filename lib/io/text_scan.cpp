/* elsa io: text input and value checks shared by the scanners. */
#include "io/mesh_file_internal.h"

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>

namespace elsa_io
{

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

bool beyond_float(double x)
{
    return std::isfinite(x) && std::fabs(x) > (double)FLT_MAX;
}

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

} // namespace elsa_io
