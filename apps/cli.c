/* Shared plumbing of the `elsa` commands. */
#include "cli.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

int cli_fail(const char *cmd, const elsa_context *ctx)
{
    fprintf(stderr, "elsa %s: %s\n", cmd, elsa_context_message(ctx));
    return elsa_exit_code(elsa_context_status(ctx));
}

int cli_error(const char *cmd, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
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
    fprintf(stderr, "elsa %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\ntry 'elsa %s --help'\n", cmd);
    va_end(ap);
    return CLI_USAGE;
}

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void cli_progress_start(cli_progress *p, const char *label, long total, int quiet)
{
    p->enabled = !quiet && isatty(STDERR_FILENO);
    p->label = label;
    p->total = total;
    p->done = 0;
    p->started = p->last = cli_now();
}

void cli_progress_step(cli_progress *p, long done)
{
    p->done = done;
    if (!p->enabled)
        return;
    double now = cli_now();
    if (now - p->last < 0.1 && done < p->total)
        return;
    p->last = now;
    int width = 30, filled = p->total > 0 ? (int)(width * done / p->total) : 0;
    char bar[64];
    for (int i = 0; i < width; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[width] = '\0';
    fprintf(stderr, "\r%s [%s] %ld/%ld %.1fs", p->label, bar, done, p->total, now - p->started);
    fflush(stderr);
}

void cli_progress_end(cli_progress *p)
{
    if (!p->enabled)
        return;
    cli_progress_step(p, p->total);
    fputc('\n', stderr);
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
    if (sscanf(text, "%lf:%lf:%d%n", &a, &b, &n, &used) != 3 || text[used] != '\0' || n < 1) {
        cli_usage_error(cmd, "'%s' is not a range FROM:TO:COUNT", text);
        return -1;
    }
    double *v = malloc(sizeof(double) * (size_t)n);
    if (!v)
        return -1;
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
