/* Shared plumbing of the `elsa` commands: errors and exit codes, progress on
 * a terminal, JSON output, number lists.  Every command is
 * `int elsa_cmd_<name>(int argc, char **argv)` returning an exit code
 * (DESIGN.md section 6: 0 ok, 1 usage, 2 bad input, 3 numerical, 4 I/O). */
#ifndef ELSA_APPS_CLI_H
#define ELSA_APPS_CLI_H

#include <stdio.h>

#include "elsa.h"

enum { CLI_OK = 0, CLI_USAGE = 1, CLI_INPUT = 2, CLI_NUMERIC = 3, CLI_IO = 4 };

/* Prints "elsa <cmd>: <context message>" on stderr, returns the exit code
 * for the context's status. */
int cli_fail(const char *cmd, const elsa_context *ctx);

/* Prints "elsa <cmd>: <formatted>" on stderr and returns code. */
int cli_error(const char *cmd, int code, const char *fmt, ...) ELSA_PRINTF(3, 4);

/* Prints a usage error plus "try 'elsa <cmd> --help'" and returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...) ELSA_PRINTF(2, 3);

/* main keeps the program's arguments here once (getopt's own messages are
 * off: opterr = 0), so that a command's getopt '?' becomes one line naming
 * the option: cli_unknown_option(cmd) returns CLI_USAGE. */
void cli_keep_args(int argc, char *const *argv);
int cli_unknown_option(const char *cmd);

/* Progress on stderr, only when stderr is a terminal and not quiet. */
typedef struct cli_progress {
    int enabled;
    const char *label;
    long total, done;
    double started, last;
} cli_progress;

void cli_progress_start(cli_progress *p, const char *label, long total, int quiet);
void cli_progress_step(cli_progress *p, long done);
void cli_progress_end(cli_progress *p);

/* Wall-clock seconds (monotonic). */
double cli_now(void);

/* Writes s as a JSON string literal (with quotes) to f. */
void cli_json_string(FILE *f, const char *s);

/* Parses a comma-separated list of doubles into a new array (*out, free());
 * returns the count, or -1 with a message on stderr on bad syntax. */
int cli_parse_doubles(const char *cmd, const char *text, double **out);

/* Parses "a:b:n" into n evenly spaced values from a to b (n >= 1); -1 on
 * bad syntax. */
int cli_parse_range(const char *cmd, const char *text, double **out);

/* 1 when path ends with ext (case-insensitive, ext with the dot). */
int cli_has_extension(const char *path, const char *ext);

/* Reads a text file of numbers, one per line ('#' comments and blank lines
 * skipped; "nan" allowed) into a new array (*out, free()), *n the count.
 * Errors (in ctx): ELSA_EIO when unreadable, ELSA_EINPUT naming the line of
 * something that is not a number. */
int cli_read_vector(elsa_context *ctx, const char *path, double **out, int64_t *n);

/* Writes n numbers, one per line (%.17g), to path via a temporary file and
 * rename.  Errors: ELSA_EIO. */
int cli_write_vector(elsa_context *ctx, const char *path, const double *v, int64_t n);

/* An output pattern such as "walk_%d.obj": 1 with exactly one integer
 * conversion (%d, %i, %u, optionally with flags 0/- and a width; %% escapes
 * allowed), 0 with none, -1 when malformed. */
int cli_pattern_kind(const char *p);

/* The file name for index i from a pattern that cli_pattern_kind accepted. */
void cli_pattern_name(char *buf, size_t size, const char *pattern, int i);

/* The commands. */
int elsa_cmd_info(int argc, char **argv);
int elsa_cmd_import(int argc, char **argv);
int elsa_cmd_export(int argc, char **argv);

/* elsa info on stores (cmd_info_store.c): 1 when path looks like an HDF5
 * store (signature or .h5/.hdf5); describes n stores, returns the exit code. */
int cli_is_store(const char *path);
int cli_info_store(int n, char **paths, int json);
int elsa_cmd_synth(int argc, char **argv);
int elsa_cmd_procrustes(int argc, char **argv);
int elsa_cmd_render(int argc, char **argv);
int elsa_cmd_plot(int argc, char **argv);
int elsa_cmd_embed(int argc, char **argv);
int elsa_cmd_interp(int argc, char **argv);
int elsa_cmd_conformal(int argc, char **argv);
int elsa_cmd_close_holes(int argc, char **argv);
/* statistics in edge-length space (cmd_stats*.c) */
int elsa_cmd_mean(int argc, char **argv);
int elsa_cmd_pca(int argc, char **argv);
int elsa_cmd_project(int argc, char **argv);
int elsa_cmd_walk(int argc, char **argv);
int elsa_cmd_dist(int argc, char **argv);
int elsa_cmd_expr(int argc, char **argv);
int elsa_cmd_compare(int argc, char **argv);

#endif
