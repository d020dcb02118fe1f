/* Shared plumbing of the `elsa` commands. */
#include "cli.h"

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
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

int cli_fail(const char *cmd, const elsa_context *ctx)
{
    clear_bar();
    fprintf(stderr, "elsa %s: %s\n", cmd, elsa_context_message(ctx));
    return elsa_exit_code(elsa_context_status(ctx));
}

int cli_error(const char *cmd, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    clear_bar();
    fprintf(stderr, "elsa %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return code;
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    clear_bar();
    fprintf(stderr, "elsa %s: ", cmd);
    vfprintf(stderr, fmt, ap);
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

int cli_read_vector(elsa_context *ctx, const char *path, double **out, int64_t *n)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1024, cnt = 0;
    double *v = malloc(cap * sizeof *v);
    char line[512];
    long lineno = 0;
    int rc = v ? ELSA_OK : elsa_error(ctx, ELSA_ENOMEM, "out of memory");
    while (!rc && fgets(line, sizeof line, f)) {
        lineno++;
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#' || *p == '\n' || *p == '\r' || *p == '\0')
            continue;
        char *end;
        double x = strtod(p, &end);
        while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')
            end++;
        if (end == p || *end) {
            line[strcspn(line, "\r\n")] = '\0';
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: line %ld: '%s' is not a number", path, lineno,
                            line);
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
    if (!rc && ferror(f))
        rc = elsa_error(ctx, ELSA_EIO, "%s: read error", path);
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
        while (*p == '0' || *p == '-')
            p++;
        while (*p >= '0' && *p <= '9')
            p++;
        if (*p != 'd' && *p != 'i' && *p != 'u')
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

static void folder_of(const char *path, char *buf, size_t size);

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
        folder_of(path, dir, sizeof dir);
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

/* The folder part of path ("." when there is none) into buf. */
static void folder_of(const char *path, char *buf, size_t size)
{
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/') /* "out/" is the folder out itself */
        n--;
    const char *slash = NULL;
    for (size_t i = 0; i < n; i++)
        if (path[i] == '/')
            slash = path + i;
    if (!slash)
        snprintf(buf, size, ".");
    else if (slash == path)
        snprintf(buf, size, "/");
    else
        snprintf(buf, size, "%.*s", (int)(slash - path), path);
}

/* The base name of path (after the last '/', trailing slashes ignored). */
static const char *base_of(const char *path, char *buf, size_t size)
{
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/')
        n--;
    size_t k = n;
    while (k > 0 && path[k - 1] != '/')
        k--;
    snprintf(buf, size, "%.*s", (int)(n - k), path + k);
    return buf;
}

/* Whether the frame-name pattern p (one %d, %0Nd or %Nd; %% a literal %)
 * names path for some frame: same folder, and the base name read as the
 * pattern's text around a run of digits. */
static int pattern_names(const char *p, const char *path)
{
    char dp[4096], di[4096], bp[1024], bi[1024];
    folder_of(p, dp, sizeof dp);
    folder_of(path, di, sizeof di);
    if (strchr(dp, '%') || !elsa_file_same(dp, di))
        return 0;
    const char *q = base_of(p, bp, sizeof bp), *t = base_of(path, bi, sizeof bi);
    while (*q) {
        if (q[0] == '%' && q[1] == '%') {
            if (*t++ != '%')
                return 0;
            q += 2;
        } else if (*q == '%') {
            q++;
            while (*q == '0' || *q == '-' || (*q >= '1' && *q <= '9'))
                q++;
            if (*q++ != 'd' || !isdigit((unsigned char)*t))
                return 0;
            while (isdigit((unsigned char)*t))
                t++;
        } else if (*q++ != *t++) {
            return 0;
        }
    }
    return *t == '\0';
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

int cli_check_outputs(const char *cmd, const char *const *in, int n_in, const char *const *out,
                      int n_out)
{
    for (int i = 0; i < n_out; i++) {
        const char *o = out[i];
        if (!o || !strcmp(o, "-"))
            continue;
        int pattern = strchr(o, '%') != NULL;
        for (int j = 0; j < n_in; j++) {
            char buf[4096];
            const char *f = in[j] ? input_file(in[j], buf, sizeof buf) : NULL;
            if (f && (pattern ? pattern_names(o, f) : !strcmp(o, f) || elsa_file_same(o, f)))
                return cli_usage_error(cmd, "%s: would overwrite the input %s", o, in[j]);
        }
        for (int j = 0; j < i; j++)
            if (out[j] && strcmp(out[j], "-") &&
                (!strcmp(o, out[j]) || (!pattern && elsa_file_same(o, out[j])) ||
                 (pattern && pattern_names(o, out[j]))))
                return cli_usage_error(cmd, "%s: given for two outputs", o);
        /* an existing FIFO or device is written in place (cli_out): it
         * needs to be writable, not its folder */
        struct stat st;
        if (!pattern && stat(o, &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
            if (access(o, W_OK) != 0)
                return cli_error(cmd, CLI_IO, "%s: cannot write: %s", o, strerror(errno));
            continue;
        }
        char dir[4096];
        folder_of(o, dir, sizeof dir);
        if (strchr(dir, '%'))
            continue; /* a folder per frame: checked as each frame is written */
        if (stat(dir, &st) != 0)
            return cli_error(cmd, CLI_IO, "%s: cannot write: folder %s: %s", o, dir,
                             strerror(errno));
        if (!S_ISDIR(st.st_mode))
            return cli_error(cmd, CLI_IO, "%s: cannot write: %s is not a folder", o, dir);
        if (access(dir, W_OK | X_OK) != 0)
            return cli_error(cmd, CLI_IO, "%s: cannot write: folder %s: %s", o, dir,
                             strerror(errno));
    }
    return CLI_OK;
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

int cli_read_mesh(elsa_context *ctx, const char *arg, const elsa_read_options *ro,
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
                    const double *L, const elsa_bending_range *range, double margin)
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
