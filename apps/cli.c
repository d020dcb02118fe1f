/* Shared plumbing of the `elsa` commands. */
#include "cli.h"

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* Whether a progress bar is on the terminal's last line (cleared before
 * an error message). */
static int bar_drawn;

static void clear_bar(void)
{
    if (bar_drawn)
        fputs("\r\033[K", stderr);
    bar_drawn = 0;
}

/* The library names its own options (the options-struct field or the
 * parameter); a command's user names its flags.  Each phrase is replaced
 * where it stands as whole words, not already a flag. */
static const struct {
    const char *lib, *flag;
} flag_names[] = {
    {"from and to", "--from and --to"},             /* stats/expression.c */
    {"reorder matches it", "--reorder matches it"}, /* store/import.c */
    {"choose another script", "choose another --script"},
    {"choose another png", "choose another -o"},    /* render/plot.c */
    {"modes =", "--modes"},                         /* stats/pca.c */
    {"the read option triangulate splits it", "--triangulate splits it"}, /* io */
};

static int word_char(char c)
{
    return isalnum((unsigned char)c) || c == '_';
}

/* text with the library's option names replaced by the command's flags,
 * into buf (size bytes); text itself when it does not fit. */
static const char *name_flags(const char *text, char *buf, size_t size)
{
    size_t n = 0;
    for (const char *p = text; *p;) {
        const char *flag = NULL;
        size_t len = 0;
        if (p == text || (!word_char(p[-1]) && p[-1] != '-'))
            for (size_t i = 0; i < sizeof flag_names / sizeof flag_names[0] && !flag; i++) {
                len = strlen(flag_names[i].lib);
                if (!strncmp(p, flag_names[i].lib, len) && !word_char(p[len]))
                    flag = flag_names[i].flag;
            }
        size_t add = flag ? strlen(flag) : 1;
        if (n + add >= size)
            return text;
        memcpy(buf + n, flag ? flag : p, add);
        n += add;
        p += flag ? len : 1;
    }
    buf[n] = '\0';
    return buf;
}

/* "elsa CMD: " and the message (its flags named), without the newline. */
static void print_error(const char *cmd, const char *fmt, va_list ap)
{
    char text[2048], named[2560];
    va_list copy;
    va_copy(copy, ap);
    int n = vsnprintf(text, sizeof text, fmt, copy);
    va_end(copy);
    clear_bar();
    fprintf(stderr, "elsa %s: ", cmd);
    if (n >= 0 && (size_t)n < sizeof text)
        fputs(name_flags(text, named, sizeof named), stderr);
    else
        vfprintf(stderr, fmt, ap);
}

static void print_error_line(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    print_error(cmd, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int cli_fail(const char *cmd, const elsa_context *ctx)
{
    print_error_line(cmd, "%s", elsa_context_message(ctx));
    return elsa_exit_code(elsa_context_status(ctx));
}

int cli_error(const char *cmd, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    print_error(cmd, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return code;
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    print_error(cmd, fmt, ap);
    fprintf(stderr, "\ntry 'elsa %s --help'\n", cmd);
    va_end(ap);
    return CLI_USAGE;
}

/* What cli_getopt refused last, as a phrase for cli_unknown_option ("unknown
 * option '--mode' (...)"), and the option as written (without "=value");
 * empty when nothing. */
static char cli_refusal[512];
static char cli_refused[256];

/* Why getopt_long returned '?' or ':' for element el (the long options are
 * longopts): unknown, abbreviated (ambiguous), lacking or refusing an
 * argument. */
static void explain_long(const char *el, const struct option *longopts)
{
    size_t n = strcspn(el + 2, "=");
    char cands[200] = "";
    size_t used = 0;
    snprintf(cli_refused, sizeof cli_refused, "%.*s", (int)(n + 2), el);
    for (const struct option *o = longopts; o && o->name; o++) {
        if (strlen(o->name) == n && !strncmp(o->name, el + 2, n)) {
            snprintf(cli_refusal, sizeof cli_refusal, "option '--%s' %s", o->name,
                     o->has_arg == no_argument && el[2 + n] == '=' ? "takes no argument"
                                                                   : "lacks its argument");
            return;
        }
        if (n > 0 && !strncmp(o->name, el + 2, n) && used + strlen(o->name) + 6 < sizeof cands)
            used += (size_t)snprintf(cands + used, sizeof cands - used, "%s--%s",
                                     used ? ", " : "", o->name);
    }
    if (used)
        snprintf(cli_refusal, sizeof cli_refusal,
                 "unknown option '%s' (long options are not abbreviated: %s?)", cli_refused,
                 cands);
    else
        snprintf(cli_refusal, sizeof cli_refusal, "unknown option '%s'", cli_refused);
}

int cli_getopt(int argc, char **argv, const char *shortopts, const struct option *longopts)
{
    int li = -1;
    cli_refusal[0] = cli_refused[0] = '\0';
    int c = getopt_long(argc, argv, shortopts, longopts, &li);
    if (c == '?' || c == ':') {
        const char *el = optind >= 2 && optind - 1 < argc ? argv[optind - 1] : "";
        const char *sc = optopt > ' ' && optopt < 127 ? strchr(shortopts, optopt) : NULL;
        if (!strncmp(el, "--", 2) && el[2])
            explain_long(el, longopts);
        else if (sc && sc[1] == ':')
            snprintf(cli_refusal, sizeof cli_refusal, "option '-%c' lacks its argument", optopt);
        else if (optopt > ' ' && optopt < 127)
            snprintf(cli_refusal, sizeof cli_refusal, "unknown option '-%c'", optopt);
        else
            snprintf(cli_refusal, sizeof cli_refusal, "unknown option");
        return c;
    }
    if (c == -1 || li < 0 || optind < 2)
        return c;
    /* the element just read: before its separate argument, if it had one */
    const char *el = optarg && optind >= 3 && optarg == argv[optind - 1] ? argv[optind - 2]
                                                                          : argv[optind - 1];
    const char *name = longopts[li].name;
    size_t n = strcspn(el + 2, "=");
    if (strncmp(el, "--", 2) != 0 || n != strlen(name) || strncmp(el + 2, name, n) != 0) {
        explain_long(el, longopts);
        return '?';
    }
    return c;
}

const char *cli_getopt_error(void)
{
    return cli_refusal[0] ? cli_refusal : NULL;
}

int cli_unknown_option(const char *cmd)
{
    return cli_usage_error(cmd, "%s", cli_refusal[0] ? cli_refusal : "unknown option");
}

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Whether --progress was given (set once by main before the command). */
static int progress_requested;

void cli_progress_request(int on)
{
    progress_requested = on;
}

void cli_progress_start(cli_progress *p, const char *label, long total, int quiet)
{
    p->mode = quiet ? 0 : isatty(STDERR_FILENO) ? 1 : progress_requested ? 2 : 0;
    p->label = label;
    p->total = total > 0 ? total : 1;
    p->done = 0;
    p->ended = 0;
    p->started = cli_now();
    p->last = p->started - 1;
}

/* Draws the bar or prints a line for p->done, with note (may be NULL). */
static void progress_show(cli_progress *p, double now, const char *note)
{
    const double t = now - p->started;
    if (p->mode == 2) {
        fprintf(stderr, "elsa %s: %ld/%ld, %.1f s%s%s\n", p->label, p->done, p->total, t,
                note ? ": " : "", note ? note : "");
    } else {
        int width = 30, filled = (int)(width * p->done / p->total);
        char bar[64];
        for (int i = 0; i < width; i++)
            bar[i] = i < filled ? '#' : '.';
        bar[width] = '\0';
        fprintf(stderr, "\r%s [%s] %ld/%ld %.1fs%s%.60s\033[K", p->label, bar, p->done,
                p->total, t, note ? ": " : "", note ? note : "");
        bar_drawn = 1;
    }
    fflush(stderr);
    p->last = now;
}

void cli_progress_step(cli_progress *p, long done)
{
    p->done = done < 0 ? 0 : done > p->total ? p->total : done;
    if (!p->mode)
        return;
    double now = cli_now();
    double gap = p->mode == 1 ? 0.1 : 0.2;
    if (p->mode == 2 && p->done == p->total)
        return; /* cli_progress_end says "done" */
    if (now - p->last < gap && p->done < p->total && p->done > 1)
        return;
    progress_show(p, now, NULL);
}

void cli_progress_note(cli_progress *p, long done, const char *fmt, ...)
{
    p->done = done < 0 ? 0 : done > p->total ? p->total : done;
    if (!p->mode)
        return;
    char note[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(note, sizeof note, fmt, ap);
    va_end(ap);
    progress_show(p, cli_now(), note);
}

void cli_progress_end(cli_progress *p)
{
    if (!p->mode || p->ended)
        return;
    p->ended = 1;
    double t = cli_now() - p->started;
    if (p->done < p->total) /* stopped by an error: its message follows */
        clear_bar();
    else if (p->mode == 2)
        fprintf(stderr, "elsa %s: done, %.1f s\n", p->label, t);
    else
        fprintf(stderr, "\r%s done, %.1fs\033[K\n", p->label, t);
    bar_drawn = 0;
    fflush(stderr);
}

const char *cli_escape(const char *s, char *buf, size_t size)
{
    size_t o = 0;
    if (!size)
        return buf;
    for (const unsigned char *p = (const unsigned char *)s; *p && o + 5 < size;) {
        /* a valid UTF-8 sequence is copied whole */
        int n = *p >= 0xf0 && *p <= 0xf4 ? 4 : *p >= 0xe0 ? 3 : *p >= 0xc2 ? 2 : 1;
        char seq[5] = {0};
        int valid = 1;
        for (int i = 0; i < n && valid; i++) {
            seq[i] = (char)p[i];
            valid = i == 0 || (p[i] & 0xc0) == 0x80;
        }
        if (*p >= 0x80 && n > 1 && valid && elsa_store_text_valid(seq, 0)) {
            if (o + (size_t)n + 1 >= size)
                break;
            memcpy(buf + o, p, (size_t)n);
            o += (size_t)n;
            p += n;
            continue;
        }
        if (*p == '\\')
            o += (size_t)snprintf(buf + o, size - o, "\\\\");
        else if (*p == '\n')
            o += (size_t)snprintf(buf + o, size - o, "\\n");
        else if (*p == '\t')
            o += (size_t)snprintf(buf + o, size - o, "\\t");
        else if (*p < 0x20 || *p >= 0x7f)
            o += (size_t)snprintf(buf + o, size - o, "\\x%02x", *p);
        else
            buf[o++] = (char)*p;
        p++;
    }
    buf[o] = '\0';
    return buf;
}

void cli_csv_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

void cli_matrix_csv(FILE *f, int64_t n, char *const *names, const double *D)
{
    fputs("name", f);
    for (int64_t j = 0; j < n; j++) {
        fputc(',', f);
        cli_csv_field(f, names[j]);
    }
    fputc('\n', f);
    for (int64_t i = 0; i < n; i++) {
        cli_csv_field(f, names[i]);
        for (int64_t j = 0; j < n; j++)
            fprintf(f, ",%.17g", D[i * n + j]);
        fputc('\n', f);
    }
}

void cli_json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c == '\n')
            fputs("\\n", f);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

int cli_parse_doubles(const char *cmd, const char *text, double **out)
{
    int n = 1;
    for (const char *p = text; *p; p++)
        n += *p == ',';
    double *v = malloc(sizeof(double) * (size_t)n);
    if (!v)
        return -1;
    const char *p = text;
    for (int i = 0; i < n; i++) {
        char *end;
        v[i] = strtod(p, &end);
        if (end == p || (*end != ',' && *end != '\0')) {
            cli_usage_error(cmd, "'%s' is not a comma-separated list of numbers", text);
            free(v);
            return -1;
        }
        p = end + (*end == ',');
    }
    *out = v;
    return n;
}

int cli_parse_range(const char *cmd, const char *text, double **out)
{
    double a, b;
    int n, used = 0;
    if (sscanf(text, "%lf:%lf:%d%n", &a, &b, &n, &used) != 3 || text[used] != '\0' || n < 1 ||
        n > CLI_RANGE_MAX) {
        cli_usage_error(cmd, "'%s' is not a range FROM:TO:COUNT (COUNT 1..%d)", text,
                        CLI_RANGE_MAX);
        return -1;
    }
    double *v = malloc(sizeof(double) * (size_t)n);
    if (!v) {
        cli_error(cmd, CLI_IO, "out of memory");
        return -1;
    }
    for (int i = 0; i < n; i++)
        v[i] = n == 1 ? a : a + (b - a) * i / (n - 1);
    *out = v;
    return n;
}

int cli_has_extension(const char *path, const char *ext)
{
    size_t n = strlen(path), m = strlen(ext);
    return n >= m && strcasecmp(path + n - m, ext) == 0;
}

int cli_getline(elsa_context *ctx, FILE *f, const char *path, char **line, size_t *cap,
                long *lineno)
{
    errno = 0;
    ssize_t got = getline(line, cap, f);
    if (got < 0) {
        if (ferror(f))
            return elsa_error(ctx, ELSA_EIO, "%s: read error: %s", path,
                              strerror(errno ? errno : EIO));
        return 0;
    }
    ++*lineno;
    size_t len = strlen(*line);
    if (len != (size_t)got)
        return elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: holds a NUL byte (not a text file?)",
                          path, *lineno);
    if (got > CLI_LINE_MAX)
        return elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: longer than %d bytes", path, *lineno,
                          CLI_LINE_MAX);
    while (len && ((*line)[len - 1] == '\n' || (*line)[len - 1] == '\r'))
        (*line)[--len] = '\0';
    return 1;
}

int cli_read_vector(elsa_context *ctx, const char *path, double **out, int64_t *n)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1024, cnt = 0, lcap = 0;
    double *v = malloc(cap * sizeof *v);
    char *line = NULL;
    long lineno = 0;
    int rc = v ? ELSA_OK : elsa_error(ctx, ELSA_ENOMEM, "out of memory"), got;
    while (!rc && (got = cli_getline(ctx, f, path, &line, &lcap, &lineno)) != 0) {
        if (got < 0) {
            rc = elsa_context_status(ctx);
            break;
        }
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#' || *p == '\0')
            continue;
        char *end;
        double x = strtod(p, &end);
        while (*end == ' ' || *end == '\t')
            end++;
        if (end == p || *end) {
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: '%.200s' is not a number", path,
                            lineno, line);
            break;
        }
        if (cnt == cap) {
            double *w = realloc(v, 2 * cap * sizeof *v);
            if (!w) {
                rc = elsa_error(ctx, ELSA_ENOMEM, "out of memory");
                break;
            }
            v = w;
            cap *= 2;
        }
        v[cnt++] = x;
    }
    free(line);
    fclose(f);
    if (rc) {
        free(v);
        return rc;
    }
    *out = v;
    *n = (int64_t)cnt;
    return ELSA_OK;
}

int cli_write_vector(elsa_context *ctx, const char *path, const double *v, int64_t n)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp-XXXXXX", path) >= (int)sizeof tmp)
        return elsa_error(ctx, ELSA_EIO, "%s: path too long", path);
    int fd = elsa_file_temp(tmp);
    if (fd < 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot create: %s", path, strerror(errno));
    FILE *f = fdopen(fd, "w");
    if (!f) {
        close(fd);
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
    for (int64_t i = 0; i < n; i++)
        fprintf(f, "%.17g\n", v[i]);
    int bad = ferror(f);
    bad |= fclose(f) != 0;
    if (bad || rename(tmp, path) != 0) {
        int err = errno;
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", path, strerror(err));
    }
    return ELSA_OK;
}

int cli_pattern_kind(const char *p)
{
    int conversions = 0;
    for (; *p; p++) {
        if (*p != '%')
            continue;
        if (p[1] == '%') {
            p++;
            continue;
        }
        p++;
        if (*p == '0' && p[1] >= '1' && p[1] <= '9') /* %0Nd, N = 1..9 */
            p += 2;
        if (*p != 'd')
            return -1;
        conversions++;
    }
    return conversions == 0 ? 0 : conversions == 1 ? 1 : -1;
}

void cli_pattern_name(char *buf, size_t size, const char *pattern, int i)
{
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    snprintf(buf, size, pattern, i);
#pragma GCC diagnostic pop
}

int cli_out_open(elsa_context *ctx, const char *path, cli_out *o)
{
    o->path = path;
    o->tmp[0] = '\0';
    o->direct = 0;
    o->f = NULL;
    if (!path)
        return elsa_error(ctx, ELSA_EUSAGE, "cli_out_open: no path");
    if (!strcmp(path, "-")) {
        o->f = stdout;
        return ELSA_OK;
    }
    /* a link is written through (its target replaced, not the link); a
     * FIFO, a device or a terminal is written in place, never renamed over */
    struct stat st;
    snprintf(o->dest, sizeof o->dest, "%s", path);
    if (lstat(path, &st) == 0 && S_ISLNK(st.st_mode) && !realpath(path, o->dest)) {
        /* a dangling link: its target, relative to the link's folder */
        char target[4096];
        ssize_t n = readlink(path, target, sizeof target - 1);
        target[n > 0 ? n : 0] = '\0';
        char dir[4096];
        elsa_file_split(path, dir, sizeof dir, NULL, 0);
        if (n <= 0)
            snprintf(o->dest, sizeof o->dest, "%s", path);
        else if (target[0] == '/')
            snprintf(o->dest, sizeof o->dest, "%s", target);
        else
            snprintf(o->dest, sizeof o->dest, "%.2000s/%.2000s", dir, target);
    }
    if (stat(o->dest, &st) == 0 && !S_ISREG(st.st_mode)) {
        o->direct = 1;
        o->f = fopen(o->dest, "w");
        return o->f ? ELSA_OK
                    : elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
    if (snprintf(o->tmp, sizeof o->tmp, "%s.tmp-XXXXXX", o->dest) >= (int)sizeof o->tmp) {
        o->tmp[0] = '\0';
        return elsa_error(ctx, ELSA_EIO, "%s: path too long", path);
    }
    int fd = elsa_file_temp(o->tmp);
    if (fd < 0) {
        o->tmp[0] = '\0';
        return elsa_error(ctx, ELSA_EIO, "%s: cannot create: %s", path, strerror(errno));
    }
    o->f = fdopen(fd, "w");
    if (!o->f) {
        close(fd);
        unlink(o->tmp);
        o->tmp[0] = '\0';
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
    return ELSA_OK;
}

int cli_out_commit(elsa_context *ctx, cli_out *o)
{
    if (o->f == stdout || o->direct) {
        int bad = fflush(o->f) != 0 || ferror(o->f);
        int err = errno;
        if (o->direct)
            bad |= fclose(o->f) != 0;
        o->f = NULL;
        return bad ? elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", o->direct ? o->path
                                : "stdout", strerror(err ? err : EIO))
                   : ELSA_OK;
    }
    int bad = ferror(o->f);
    bad |= fflush(o->f) != 0;
    bad |= fsync(fileno(o->f)) != 0;
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (bad || rename(o->tmp, o->dest) != 0) {
        int err = errno;
        unlink(o->tmp);
        o->tmp[0] = '\0';
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", o->path, strerror(err));
    }
    o->tmp[0] = '\0';
    return ELSA_OK;
}

void cli_out_abort(cli_out *o)
{
    if (o->f && o->f != stdout)
        fclose(o->f);
    o->f = NULL;
    if (o->tmp[0])
        unlink(o->tmp);
    o->tmp[0] = '\0';
}

/* An input as a file name: a store row "STORE.h5:NAME" or "STORE.h5:#ROW"
 * names STORE.h5. */
static const char *input_file(const char *in, char *buf, size_t size)
{
    struct stat st;
    const char *colon = strrchr(in, ':');
    if (!colon || colon == in || stat(in, &st) == 0)
        return in;
    snprintf(buf, size, "%.*s", (int)(colon - in), in);
    return buf;
}

/* One file a command writes, by identity: the device and inode of an
 * existing file, else its real folder and base name. */
typedef struct out_key {
    int exists;
    dev_t dev;
    ino_t ino;
    char *where;   /* "realfolder/base" when it does not exist */
    const char *given; /* the output as given (the pattern for frames) */
    int frame;     /* its frame index, -1 for a plain output */
} out_key;

static int cmp_key(const void *pa, const void *pb)
{
    const out_key *a = pa, *b = pb;
    if (a->exists != b->exists)
        return a->exists - b->exists;
    if (a->exists) {
        if (a->dev != b->dev)
            return a->dev < b->dev ? -1 : 1;
        return a->ino < b->ino ? -1 : a->ino > b->ino;
    }
    return strcmp(a->where, b->where);
}

/* Fills k for the file name o (exit status on a folder that cannot take
 * it, with the message printed). */
static int make_key(const char *cmd, const char *o, out_key *k)
{
    struct stat st;
    memset(k, 0, sizeof *k);
    if (stat(o, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return cli_error(cmd, CLI_IO, "%s: cannot write: is a folder", o);
        k->exists = 1;
        k->dev = st.st_dev;
        k->ino = st.st_ino;
        /* an existing FIFO or device is written in place (cli_out): it
         * needs to be writable, not its folder */
        if (!S_ISREG(st.st_mode)) {
            if (access(o, W_OK) != 0)
                return cli_error(cmd, CLI_IO, "%s: cannot write: %s", o, strerror(errno));
            return CLI_OK;
        }
    }
    char dir[4096], real[PATH_MAX], base[1024];
    elsa_file_split(o, dir, sizeof dir, NULL, 0);
    if (stat(dir, &st) != 0)
        return cli_error(cmd, CLI_IO, "%s: cannot write: folder %s: %s", o, dir,
                         strerror(errno));
    if (!S_ISDIR(st.st_mode))
        return cli_error(cmd, CLI_IO, "%s: cannot write: %s is not a folder", o, dir);
    if (access(dir, W_OK | X_OK) != 0)
        return cli_error(cmd, CLI_IO, "%s: cannot write: folder %s: %s", o, dir,
                         strerror(errno));
    if (k->exists)
        return CLI_OK;
    if (!realpath(dir, real))
        return cli_error(cmd, CLI_IO, "%s: cannot write: folder %s: %s", o, dir,
                         strerror(errno));
    elsa_file_split(o, NULL, 0, base, sizeof base);
    size_t n = strlen(real) + strlen(base) + 2;
    if (!(k->where = malloc(n)))
        return cli_error(cmd, CLI_IO, "out of memory");
    snprintf(k->where, n, "%s/%s", real, base);
    return CLI_OK;
}

/* A folder output o ("DIR/", replaced whole): no input may lie in it (by
 * real path), and its parent must be writable. */
static int check_folder(const char *cmd, const char *o, const char *const *in, int n_in)
{
    char real[PATH_MAX], dir[4096];
    struct stat st;
    if (realpath(o, real)) {
        size_t n = strlen(real);
        for (int j = 0; j < n_in; j++) {
            char buf[4096], r[PATH_MAX];
            const char *f = in[j] ? input_file(in[j], buf, sizeof buf) : NULL;
            if (f && realpath(f, r) && !strncmp(r, real, n) && (r[n] == '/' || !r[n] || n == 1))
                return cli_usage_error(cmd, "%s: replacing this folder would remove the input "
                                       "%s", o, in[j]);
        }
    }
    elsa_file_split(o, dir, sizeof dir, NULL, 0);
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode) || access(dir, W_OK | X_OK) != 0)
        return cli_error(cmd, CLI_IO, "%s: cannot write: folder %s: %s", o, dir,
                         errno ? strerror(errno) : "not a folder");
    return CLI_OK;
}

int cli_check_files(const char *cmd, const char *const *in, int n_in, const char *const *out,
                    int n_out, int frames)
{
    /* every name written: plain outputs, and each frame of a pattern */
    size_t total = 0;
    for (int i = 0; i < n_out; i++)
        if (out[i] && strcmp(out[i], "-"))
            total += frames > 0 && cli_pattern_kind(out[i]) == 1 ? (size_t)frames : 1;
    out_key *keys = calloc(total + 1, sizeof *keys);
    struct stat *ist = calloc((size_t)n_in + 1, sizeof *ist);
    char *iexists = calloc((size_t)n_in + 1, 1);
    int code = keys && ist && iexists ? CLI_OK : cli_error(cmd, CLI_IO, "out of memory");
    for (int j = 0; j < n_in && !code; j++) {
        char buf[4096];
        const char *f = in[j] ? input_file(in[j], buf, sizeof buf) : NULL;
        iexists[j] = f && stat(f, &ist[j]) == 0;
    }
    size_t nk = 0;
    for (int i = 0; i < n_out && !code; i++) {
        const char *o = out[i];
        if (!o || !strcmp(o, "-"))
            continue;
        size_t ol = strlen(o);
        if (ol > 1 && o[ol - 1] == '/') { /* a folder replaced whole */
            code = check_folder(cmd, o, in, n_in);
            continue;
        }
        int pattern = frames > 0 && cli_pattern_kind(o) == 1;
        for (int fr = 0; fr < (pattern ? frames : 1) && !code; fr++) {
            char name[4200];
            if (pattern)
                cli_pattern_name(name, sizeof name, o, fr);
            else
                snprintf(name, sizeof name, "%s", o);
            out_key *k = &keys[nk];
            code = make_key(cmd, name, k);
            k->given = o;
            k->frame = pattern ? fr : -1;
            nk++;
            for (int j = 0; j < n_in && !code; j++) {
                char buf[4096];
                const char *f = in[j] ? input_file(in[j], buf, sizeof buf) : NULL;
                int same = !f ? 0
                           : k->exists ? iexists[j] && ist[j].st_dev == k->dev &&
                                             ist[j].st_ino == k->ino
                                       : !iexists[j] && (!strcmp(f, name) ||
                                                         elsa_file_same(f, name));
                if (same)
                    code = pattern ? cli_usage_error(cmd, "%s: frame %d (%s) would overwrite "
                                                     "the input %s", o, fr, name, in[j])
                                   : cli_usage_error(cmd, "%s: would overwrite the input %s", o,
                                                     in[j]);
            }
        }
    }
    if (!code && nk > 1) {
        qsort(keys, nk, sizeof *keys, cmp_key);
        for (size_t i = 1; i < nk && !code; i++)
            if (!cmp_key(&keys[i - 1], &keys[i])) {
                const out_key *a = &keys[i - 1], *b = &keys[i];
                if (a->given == b->given && a->frame >= 0)
                    code = cli_usage_error(cmd, "%s: frames %d and %d name one file", a->given,
                                           a->frame < b->frame ? a->frame : b->frame,
                                           a->frame < b->frame ? b->frame : a->frame);
                else if (a->frame >= 0 || b->frame >= 0) {
                    const out_key *p = a->frame >= 0 ? a : b, *q = a->frame >= 0 ? b : a;
                    code = cli_usage_error(cmd, "%s: given for two outputs (frame %d of %s)",
                                           q->given, p->frame, p->given);
                } else
                    code = cli_usage_error(cmd, "%s: given for two outputs", b->given);
            }
    }
    for (size_t i = 0; keys && i < total; i++)
        free(keys[i].where);
    free(keys);
    free(ist);
    free(iexists);
    return code;
}

int cli_check_outputs(const char *cmd, const char *const *in, int n_in, const char *const *out,
                      int n_out)
{
    return cli_check_files(cmd, in, n_in, out, n_out, 0);
}

void cli_note_stale(const char *cmd, const elsa_store *s)
{
    int64_t n = elsa_store_stale_removed(s);
    if (n > 0)
        fprintf(stderr, "elsa %s: removed %lld temporary file%s left beside %s by killed elsa "
                "processes\n", cmd, (long long)n, n == 1 ? "" : "s", elsa_store_path(s));
}

int cli_embed_failed(const elsa_embed_result *r)
{
    return !elsa_embed_result_usable(r, NULL, 0);
}

void cli_embed_failure(const elsa_embed_result *r, char *buf, size_t size)
{
    elsa_embed_result_usable(r, buf, size);
}

/* "dropped 28 faces (14 duplicated), removed 2 vertices only they used,
 * split 5 pinched vertices into 10: V 21887 -> 21890, F 43814 -> 43786". */
void cli_describe_repair(const elsa_manifold *r, char *buf, size_t size)
{
    size_t n = 0;
    buf[0] = '\0';
    if (r->dropped)
        n += (size_t)snprintf(buf + n, size - n, "dropped %d face%s (%d duplicated)%s", r->dropped,
                              r->dropped == 1 ? "" : "s", r->duplicated,
                              r->removed || r->pinched ? ", " : "");
    if (r->removed && n < size)
        n += (size_t)snprintf(buf + n, size - n, "removed %d vert%s only they used%s", r->removed,
                              r->removed == 1 ? "ex" : "ices", r->pinched ? ", " : "");
    if (r->pinched && n < size)
        n += (size_t)snprintf(buf + n, size - n, "split %d pinched vert%s into %d", r->pinched,
                              r->pinched == 1 ? "ex" : "ices", r->pinched + r->added);
    if (n < size)
        snprintf(buf + n, size - n, ": V %d -> %d, F %d -> %d", r->source_V, r->V, r->source_F,
                 r->F);
}

int cli_is_store(const char *path)
{
    return elsa_store_probe(path) || cli_has_extension(path, ".h5") ||
           cli_has_extension(path, ".hdf5");
}

int cli_read_mesh(elsa_context *ctx, const char *arg, const elsa_mesh_file_read_options *ro,
                  elsa_mesh **out)
{
    const char *colon = strrchr(arg, ':');
    struct stat st;
    if (colon && colon != arg && stat(arg, &st) != 0) {
        char store_path[4096];
        snprintf(store_path, sizeof store_path, "%.*s", (int)(colon - arg), arg);
        if (stat(store_path, &st) == 0 && cli_is_store(store_path)) {
            elsa_store *s = NULL;
            int rc = elsa_store_open(ctx, store_path, ELSA_STORE_READ, NULL, &s);
            if (rc)
                return rc;
            const char *name = colon + 1;
            int64_t row = -1;
            if (name[0] == '#') {
                char *end;
                long long r = strtoll(name + 1, &end, 10);
                if (end == name + 1 || *end || r < 0 || r >= elsa_store_N(s))
                    rc = elsa_error(ctx, ELSA_EINPUT, "%s: no row %s (the store has %lld row%s)",
                                    store_path, name, (long long)elsa_store_N(s),
                                    elsa_store_N(s) == 1 ? "" : "s");
                row = (int64_t)r;
            } else
                rc = elsa_store_row_index(ctx, s, name, &row);
            if (!rc)
                rc = elsa_store_row_mesh(ctx, s, row, out);
            elsa_store_close(&s);
            return rc;
        }
    }
    if (stat(arg, &st) != 0) /* before the extension is judged */
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", arg, strerror(errno));
    return elsa_mesh_read(ctx, arg, ro, out, NULL);
}

int cli_faces_write(elsa_context *ctx, const char *path, const elsa_topology *t, const double *X,
                    const double *L, const elsa_embed_bending_range *range, double margin)
{
    double *v = elsa_malloc(ctx, 3 * (size_t)t->F, sizeof *v);
    if (!v)
        return ELSA_ENOMEM;
    cli_out o;
    int rc = elsa_embed_face_values(ctx, t, X, L, range, margin, v);
    if (!rc)
        rc = cli_out_open(ctx, path, &o);
    if (!rc) {
        fprintf(o.f, "face,length_error,outside,intersecting\n");
        for (int32_t f = 0; f < t->F; f++)
            fprintf(o.f, "%d,%.9g,%d,%d\n", f, v[3 * f], (int)v[3 * f + 1], (int)v[3 * f + 2]);
        rc = cli_out_commit(ctx, &o);
    }
    elsa_free(v);
    return rc;
}

int cli_read_mesh_set(elsa_context *ctx, int K, char *const *args,
                      const elsa_mesh_file_read_options *ro, elsa_mesh_set **out)
{
    elsa_mesh_set *s = NULL;
    int rc = elsa_mesh_set_alloc(ctx, K, NULL, NULL, &s);
    for (int k = 0; !rc && k < K; k++) {
        elsa_mesh *m = NULL;
        rc = cli_read_mesh(ctx, args[k], ro, &m);
        if (!rc)
            rc = elsa_mesh_set_add(ctx, s, args[k], &m);
    }
    if (rc)
        elsa_mesh_set_free(&s);
    *out = s;
    return rc;
}
