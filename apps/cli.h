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

/* getopt_long with long options matched exactly, for every command and the
 * analysis programs (main sets opterr = 0): getopt_long takes any
 * unambiguous prefix of a long option as that option ("--mode 3" runs as
 * "--modes 3"); cli_getopt returns '?' for it instead.  After a '?' (or ':'
 * with a leading ':' in shortopts), cli_unknown_option(cmd) prints one line
 * saying what was wrong and returns CLI_USAGE: "unknown option '--mode'
 * (long options are not abbreviated: --modes?)", "unknown option
 * '--frob'", "option '--output' lacks its argument", "option '--json' takes
 * no argument", "unknown option '-z'"; cli_getopt_error gives that phrase
 * (NULL when the last call refused nothing).
 * Otherwise as getopt_long(argc, argv, shortopts, longopts, NULL). */
struct option;
int cli_getopt(int argc, char **argv, const char *shortopts, const struct option *longopts);
const char *cli_getopt_error(void);
int cli_unknown_option(const char *cmd);

/* Progress on stderr, for every command that can take more than a second.
 * When stderr is a terminal: a bar redrawn in place ("walk [#####.....]
 * 2/5 12.3s: embedding walk1_3.obj").  Otherwise, when --progress was given
 * (cli_progress_request): a line per step with the elapsed time ("elsa walk:
 * 2/5, 12.3 s: embedding walk1_3.obj"; steps without a note at most five a
 * second, the first and the last always), and a last line "elsa walk: done,
 * 15.0 s" (cli_progress_end after the last step; before it, as on an
 * error, it ends the bar's line and says nothing).  Nothing when quiet (-q), or when stderr is no terminal and
 * --progress was not given.  label names the command ("walk").  Steps count
 * work done: cli_progress_step(p, k) after k of total steps;
 * cli_progress_note(p, k, ...) says what comes next ("embedding the mean").
 * Progress goes to stderr only, so it never mixes with a command's output. */
typedef struct cli_progress {
    int mode;             /* 0 off, 1 bar, 2 lines */
    const char *label;
    long total, done;
    double started, last;
    int ended;
} cli_progress;

void cli_progress_start(cli_progress *p, const char *label, long total, int quiet);
void cli_progress_step(cli_progress *p, long done);
void cli_progress_note(cli_progress *p, long done, const char *fmt, ...) ELSA_PRINTF(3, 4);
void cli_progress_end(cli_progress *p);

/* Asks for progress lines when stderr is not a terminal (main, on
 * --progress: it takes the option out of any command's arguments). */
void cli_progress_request(int on);

/* Wall-clock seconds (monotonic). */
double cli_now(void);

/* s for a line of text into buf: control characters and bytes that are
 * not UTF-8 as \n, \t, \xNN, a backslash as \\; cut to size - 1 bytes.
 * Returns buf. */
const char *cli_escape(const char *s, char *buf, size_t size);

/* Writes s as a JSON string literal (with quotes) to f. */
void cli_json_string(FILE *f, const char *s);

/* Writes s as one CSV field to f: quoted (quotes doubled) when it holds a
 * comma, a quote or a line break, else as it is. */
void cli_csv_field(FILE *f, const char *s);

/* Writes the n x n matrix D (row-major) to f as CSV: a header line "name,"
 * then the n names, then one line per row, its name then its values
 * (%.17g). */
void cli_matrix_csv(FILE *f, int64_t n, char *const *names, const double *D);

/* Parses a comma-separated list of doubles into a new array (*out, free());
 * returns the count, or -1 with a message on stderr on bad syntax. */
int cli_parse_doubles(const char *cmd, const char *text, double **out);

/* Parses "a:b:n" into n evenly spaced values from a to b (1 <= n <=
 * CLI_RANGE_MAX); -1 on bad syntax, after printing why. */
#define CLI_RANGE_MAX 100000
int cli_parse_range(const char *cmd, const char *text, double **out);

/* 1 when path ends with ext (case-insensitive, ext with the dot). */
int cli_has_extension(const char *path, const char *ext);

/* The longest line the text readers take (lengths, angles, scalars, lists). */
#define CLI_LINE_MAX 65536

/* Reads the next line of f (named path in messages) into *line (getline's
 * buffer *line of *cap bytes, the caller frees it), its end of line
 * removed, and counts it in *lineno.  Returns 1 with a line, 0 at the end,
 * or a negative status with the error in ctx: ELSA_EINPUT a NUL byte in the line or one
 * longer than CLI_LINE_MAX (naming the line), ELSA_EIO a read error. */
int cli_getline(elsa_context *ctx, FILE *f, const char *path, char **line, size_t *cap,
                long *lineno);

/* Reads a text file of numbers, one per line ('#' comments and blank lines
 * skipped; "nan" allowed) into a new array (*out, free()), *n the count.
 * Errors (in ctx): ELSA_EIO when unreadable, ELSA_EINPUT naming the line of
 * something that is not a number, or those of cli_getline. */
int cli_read_vector(elsa_context *ctx, const char *path, double **out, int64_t *n);

/* Writes n numbers, one per line (%.17g), to path via a temporary file and
 * rename.  Errors: ELSA_EIO. */
int cli_write_vector(elsa_context *ctx, const char *path, const double *v, int64_t n);

/* An output pattern such as "walk_%d.obj": 1 with exactly one conversion,
 * %d or %0Nd with N = 1..9 (%% escapes a literal %), 0 with none, -1 with
 * anything else (another conversion, flag or width, or two conversions). */
int cli_pattern_kind(const char *p);

/* The file name for index i from a pattern that cli_pattern_kind accepted. */
void cli_pattern_name(char *buf, size_t size, const char *pattern, int i);

/* The commands. */
/* Writes to a temporary file beside path; cli_out_commit flushes, syncs and
 * renames it over path (atomic), cli_out_abort removes it.  path "-" means
 * stdout; a symbolic link is written through to its target; a FIFO or device
 * is written in place.  Errors (in ctx): ELSA_EIO naming path.  Zero it
 * before cli_out_open when cli_out_abort may run without it. */
typedef struct cli_out {
    FILE *f;
    char tmp[4200], dest[4200]; /* the temporary file; the file it replaces */
    const char *path;
    int direct;                 /* written in place (not a regular file) */
} cli_out;
int cli_out_open(elsa_context *ctx, const char *path, cli_out *o);
int cli_out_commit(elsa_context *ctx, cli_out *o);
void cli_out_abort(cli_out *o);

/* An input mesh into *out (elsa_mesh_free): a mesh file read with ro, or a
 * store row "STORE.h5:NAME" or "STORE.h5:#ROW" (0-based index) when arg is
 * no file and the part before its last ':' is a store (the row's mesh:
 * the store's faces, the row's positions).  Errors in ctx: ELSA_EIO (cannot
 * open), ELSA_EINPUT (no such row, a bad mesh or store), those of
 * elsa_mesh_read and elsa_store_open. */
int cli_read_mesh(elsa_context *ctx, const char *arg, const elsa_mesh_file_read_options *ro,
                  elsa_mesh **out);

/* The repair a store records (elsa_store_source) as a phrase: "dropped 28
 * faces (14 duplicated), removed 2 vertices only they used, split 5 pinched
 * vertices into 10: V 21887 -> 21890, F 43814 -> 43786", into buf. */
void cli_describe_repair(const elsa_manifold *r, char *buf, size_t size);

/* After a store was created or opened for update: says on stderr how many
 * temporary files of killed elsa processes that removed (nothing when none). */
void cli_note_stale(const char *cmd, const elsa_store *s);

/* Whether the command line reports an embedding as a numerical failure
 * (exit 3; not written under --strict): not usable by
 * elsa_embed_result_usable (the solve did not converge, an edge misses its
 * target by more than ELSA_EMBED_MAX_REL_USABLE, or the result bends
 * outside its examples' range or intersects itself more than they do). */
int cli_embed_failed(const elsa_embed_result *r);

/* Why, as a phrase for a message ("did not converge (stop: iterations,
 * closure energy 1e-3)", "bends 3.1% of its interior edges outside ..."),
 * into buf. */
void cli_embed_failure(const elsa_embed_result *r, char *buf, size_t size);

/* The per-face report of an embedding X against its target lengths L
 * (elsa_embed_face_values; range may be NULL) as CSV: face, length_error
 * (the largest relative error of its edges), outside (1 when an edge bends
 * outside the range widened by margin), intersecting (1 when in an
 * intersecting pair) -- for 'elsa render --scalar FILE --column NAME'.
 * Written through cli_out.  Returns an elsa status. */
int cli_faces_write(elsa_context *ctx, const char *path, const elsa_topology *t, const double *X,
                    const double *L, const elsa_embed_bending_range *range, double margin);

/* The one check of what a command reads against what it writes, made
 * before any work: in are every file the command reads (meshes, stores --
 * a store row STORE:NAME counts as STORE --, labels, lists, weights,
 * lengths, angles, scalars; NULL entries skipped), out every file it writes
 * (outputs, reports, scripts; NULL and "-" skipped).  With frames > 0, an
 * output that cli_pattern_kind takes for a pattern stands for the frames
 * names it makes for 0..frames-1, each checked.  No written name may be a
 * read file (by st_dev/st_ino when it exists, so links count; else by real
 * folder and base name), nor another written name (exit 1); each one's
 * folder must exist and be writable, or an existing FIFO or device be
 * writable (exit 4).  An output ending in '/' is a folder the command
 * replaces whole: no read file may lie inside it.  Prints the error and returns its exit status, or
 * CLI_OK.  cli_check_outputs is cli_check_files with frames 0 (every
 * output taken literally). */
int cli_check_files(const char *cmd, const char *const *in, int n_in, const char *const *out,
                    int n_out, int frames);
int cli_check_outputs(const char *cmd, const char *const *in, int n_in, const char *const *out,
                      int n_out);

int elsa_cmd_info(int argc, char **argv);
int elsa_cmd_import(int argc, char **argv);
int elsa_cmd_export(int argc, char **argv);

/* 1 when path looks like an HDF5 store (signature or .h5/.hdf5).
 * cli_info_store (cmd_info_store.c), elsa info on stores: describes n
 * stores (with check != 0 after reading every row and result: --verify),
 * returns the exit code. */
int cli_is_store(const char *path);
int cli_info_store(int n, char **paths, int json, int check);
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

/* Reads K >= 1 meshes of one connectivity, each a mesh file or a store row
 * (as cli_read_mesh), into *out (elsa_mesh_set_free): the first is the
 * reference, a mesh of another connectivity is refused naming it and the
 * first differing face (io/mesh_set.h).  Returns an elsa status. */
int cli_read_mesh_set(elsa_context *ctx, int K, char *const *args,
                      const elsa_mesh_file_read_options *ro, elsa_mesh_set **out);

#endif
