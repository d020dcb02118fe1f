/* Shared plumbing of the statistics commands (cmd_stats*.c): mean, pca,
 * project, walk, dist, expr, compare.  Internal to the elsa program. */
#ifndef ELSA_APPS_CMD_STATS_H
#define ELSA_APPS_CMD_STATS_H

#include <stdio.h>

#include "cli.h"

#define SC_MAX_WHERE 32

/* What to do with lengths outside the valid set (stats/validity.h). */
enum { SC_FIX_FAIL = 0, SC_FIX_CLAMP = 1, SC_FIX_SHRINK = 2 };

/* Sets *fix to want (--clamp or --shrink); the two exclude each other:
 * returns nonzero after a usage message when *fix already holds the other. */
int sc_set_fix(const char *cmd, int *fix, int want);

/* The --where and --except conditions of a command, in the order given,
 * as stats/selection.h takes them: "KEY=VALUE" and "KEY!=VALUE". */
typedef struct sc_where {
    int n;
    const char *cond[SC_MAX_WHERE];
    char text[SC_MAX_WHERE][2 * ELSA_STORE_STRING_MAX + 4];
} sc_where;

/* The option code of --except (--where is 'w'). */
#define SC_OPT_EXCEPT 0x1001

/* Appends --where KEY=VALUE (except 0) or --except KEY=VALUE (except 1,
 * stored as KEY!=VALUE); returns CLI_USAGE (with a message) when malformed
 * or too many. */
int sc_add_where(const char *cmd, sc_where *w, const char *cond, int except);

/* "elsa <argv joined by spaces>" into buf (for the provenance). */
void sc_command_line(int argc, char **argv, char *buf, size_t size);

/* Writes a CSV field (quoted when it holds a comma, quote or newline). */
void sc_csv_field(FILE *f, const char *s);

/* Opens the store for update, records the command line as provenance,
 * calls write(ctx, s, data), commits.  Returns an elsa status. */
typedef int (*sc_writer)(elsa_context *ctx, elsa_store *s, const void *data);
int sc_store_results(elsa_context *ctx, const char *path, const char *cmdline, sc_writer write,
                     const void *data);

/* Brings L (E) into the valid set as fix says, from base (E, valid, may be
 * NULL when fix != SHRINK).  what names the shape in messages.  Returns
 * ELSA_OK (*note describes what was done, "" when L was valid) or
 * ELSA_EINPUT with the validity report in ctx. */
int sc_fix_lengths(elsa_context *ctx, const elsa_topology *t, const double *base, double *L,
                   int fix, const char *what, char *note, size_t note_size);

/* Embeds L with initial angles beta (in/out, may be NULL) and reference
 * Xref (V x 3) and writes the mesh to path (faces of t); *res receives the
 * report.  Returns ELSA_OK when written; the caller checks res->converged. */
int sc_embed_write(elsa_context *ctx, elsa_embedder *emb, const elsa_topology *t,
                   const double *L, double *beta, const double *Xref, const char *path,
                   int strict, elsa_embed_result *res);

/* One line of quality for a mesh: "closure 1.2e-20  rms_rel ...". */
void sc_print_quality(FILE *f, const char *label, const elsa_embed_result *r);
/* The same as a JSON object (no trailing newline). */
void sc_json_quality(FILE *f, const elsa_embed_result *r);


/* Parses an integer >= lo into *out; -1 when malformed. */
int sc_parse_int(const char *text, long lo, long *out);

/* The shape-fix options parsed by the commands that derive lengths. */
const char *sc_fix_name(int fix);

#endif
