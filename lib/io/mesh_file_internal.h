/* elsa io internals: the scan of mesh files shared by the format readers
 * (mesh_file.cpp describes the design).  C++, not installed. */
#ifndef ELSA_IO_MESH_FILE_INTERNAL_H
#define ELSA_IO_MESH_FILE_INTERNAL_H

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "io/mesh_file.h"

namespace elsa_io
{

enum class Format { none, obj, off, ply, stl };

/* The format named by the extension of path (Format::none when none). */
Format format_of(const char *path);

/* Raises status with "<path>: <formatted text>". */
int fail(elsa_context *ctx, const char *path, int status, const char *fmt, ...) ELSA_PRINTF(4, 5);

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

inline bool is_space(char c)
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

bool token_is(const char *b, const char *e, const char *word);

/* Parses the whole token as a double (decimal, "nan", "inf"), locale-free.
 * A value that overflows becomes +-inf, one that underflows 0. */
bool parse_double(const char *b, const char *e, double &v);
bool parse_int(const char *b, const char *e, long long &v);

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
 * float (see mesh_file.cpp), and one beyond FLT_MAX sends its ASCII
 * PLY reader into an endless loop (measured: OpenMesh 9) and its OBJ/OFF
 * readers into complaints about the wrong element.  So the scan refuses it,
 * before OpenMesh ever sees the file. */
bool beyond_float(double x);

#define BEYOND_FLOAT "beyond the float range OpenMesh reads (+-%.9g)"

/* The other numbers of a vertex that OpenMesh parses as floats (OFF normals,
 * colours and texture coordinates after x y z, PLY vertex properties, OBJ
 * texture coordinates): a non-finite one or one beyond FLT_MAX makes its
 * reader lose its place and then blame a later element, so they are refused
 * here too.  tb == nullptr: binary, v as read (only the range is checked; a
 * binary non-finite float is just bits to OpenMesh). */
int check_float_value(const Ctx &c, const char *elem, long long i, const char *what,
                      const char *tb, const char *te, double v, long line);
/* check_float_value on every remaining token of t that is a number (others
 * are left alone). */
int check_rest(const Ctx &c, Tokens t, const char *elem, long long i, const char *what, long line);
/* A vertex's coordinates x: finite and within the float range (tok, tend:
 * their tokens, NULL when binary). */
int check_vertex(const Ctx &c, int32_t v, const double *x, const char *const *tok,
                 const char *const *tend, long line);
/* Reads "x y z" from the first three tokens of t into x. */
int vertex_tokens(const Ctx &c, Tokens &t, int32_t v, long line, double *x);
/* "header: <n> <what> is more than elsa handles". */
int too_many(const Ctx &c, const char *what, long long n);

/* Binary values (PLY, STL). */
enum class PT { bad, i8, u8, i16, u16, i32, u32, f32, f64 };

/* One binary value at p (size pt_size(t)), byte-swapped when swap. */
double bin_value(const unsigned char *p, PT t, bool swap);
bool host_little_endian();

/* The scanners: the file b0..e0 into s, every syntax, range and value
 * error named (obj.cpp, off.cpp, ply.cpp, stl.cpp). */
int scan_obj(const Ctx &c, const char *b0, const char *e0, Scan &s);
int scan_off(const Ctx &c, const char *b0, const char *e0, Scan &s);
int scan_ply(const Ctx &c, const char *b0, const char *e0, Scan &s);

/* STL facets as the file has them: 3 corners each (exact for ASCII,
 * float32 for binary). */
struct StlScan {
    std::vector<double> corners; /* 9 per facet */
    std::vector<long> fline;
    int32_t F() const { return (int32_t)(corners.size() / 9); }
};
int scan_stl(const Ctx &c, const char *b0, const char *e0, StlScan &s);

/* Positions as hash keys (-0 and 0 the same). */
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
Key3 key_of(const double *x);

/* First pair of faces (a < b, b smallest) with the same vertex set, or
 * {-1, -1}. */
std::array<int32_t, 2> duplicated_faces(const std::vector<int32_t> &start,
                                        const std::vector<int32_t> &idx);
/* Per-face checks of the file's polygons and the fan triangulation; tris
 * receives 3 file vertex ids per triangle, tri_face its file face.
 * Duplicated faces are refused unless keep_defects. */
int polygon_checks(const Ctx &c, const Scan &s, bool triangulate, bool keep_defects,
                   std::vector<int32_t> &tris, std::vector<int32_t> &tri_face, int32_t &n_split);

/* The mesh of V vertices X and the triangles tris. */
int build_mesh(elsa_context *ctx, int32_t V, const double *X, const std::vector<int32_t> &tris,
               elsa_mesh **out);

/* STL: with keep_defects, duplicated faces are kept and the vertices
 * OpenMesh copied for faces it could not link are merged back by position
 * like every other corner. */
int read_stl(const Ctx &c, const std::string &buf, bool keep_defects, elsa_mesh **out,
             elsa_mesh_file_read_info *info);

/* Writes m to c.path (writers.cpp). */
int write_impl(const Ctx &c, const elsa_mesh *m, const elsa_mesh_file_write_options &o);

} // namespace elsa_io

#endif
