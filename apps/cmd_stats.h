/* Shared plumbing of the statistics commands (cmd_stats*.c): mean, pca,
 * project, walk, dist, expr, compare.  Internal to the elsa program. */
#ifndef ELSA_APPS_CMD_STATS_H
#define ELSA_APPS_CMD_STATS_H

#include <stdio.h>

#include "cli.h"

#define SC_MAX_WHERE 32

/* What to do with lengths outside the valid set (stats/validity.h). */
enum { SC_FIX_FAIL = ELSA_STATS_FIX_FAIL, SC_FIX_CLAMP = ELSA_STATS_FIX_CLAMP,
       SC_FIX_SHRINK = ELSA_STATS_FIX_SHRINK };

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


/* Opens the store for update, records the command line as provenance,
 * calls write(ctx, s, data), commits.  Returns an elsa status. */
typedef int (*sc_writer)(elsa_context *ctx, elsa_store *s, const void *data);
int sc_store_results(elsa_context *ctx, const char *path, const char *cmdline, sc_writer write,
                     const void *data);

/* The length policy of stats/validity.h (elsa_stats_fix_lengths) as the
 * commands apply it: the examples' shortest lengths as the clamp's floor
 * (ex may be NULL), messages prefixed by what (the shape), and a refusal
 * under SC_FIX_FAIL naming the options that help (--clamp, --shrink). */
int sc_fix_lengths(elsa_context *ctx, const elsa_topology *t, const double *base,
                   const elsa_stats_examples *ex, double *L, int fix, const char *what,
                   char *note, size_t note_size);

/* The options of the commands that embed statistical shapes. */
#define SC_EMBEDDING_HELP                                                                   \
    "      --report-faces FILE  per-face values as CSV (face, length_error, outside,\n"      \
    "                         intersecting) for 'elsa render --scalar FILE --column'\n"      \
    "      --outside-margin RAD  widening of the rows' bending range (default 0.3)\n"        \
    "      --outside-max F    a result with more than this fraction of its edges\n"          \
    "                         outside is not usable (default 0.02)\n"

enum { SC_OPT_FACES = 1000, SC_OPT_MARGIN, SC_OPT_OUTSIDE_MAX };

#define SC_EMBEDDING_LONGOPTS                                                                \
    {"report-faces", required_argument, NULL, SC_OPT_FACES},                                  \
        {"outside-margin", required_argument, NULL, SC_OPT_MARGIN},                           \
        {"outside-max", required_argument, NULL, SC_OPT_OUTSIDE_MAX}

/* What an embedding of a statistical shape needs besides its lengths. */
typedef struct sc_embedding {
    elsa_embed_plan *emb;          /* made at the first sc_embed_write when NULL */
    elsa_stats_examples *examples; /* the rows the shape comes from */
    const elsa_store *store;
    elsa_embed_target_options target; /* embed/target.h */
    const char *faces;             /* --report-faces file or NULL */
    int strict;
} sc_embedding;

/* Embeds the statistical shape L (E) with bending targets beta (E, may be
 * NULL) and reference Xref (V x 3) as a target of the examples
 * (embed/target.h) and writes the mesh to path (faces of t) unless it is
 * not usable under --strict, and the per-face report when asked; *res
 * receives the quality.  The first call analyses t for em->emb unless the
 * caller made it.  Returns an elsa status. */
int sc_embed_write(elsa_context *ctx, sc_embedding *em, const elsa_topology *t, const double *L,
                   const double *beta, const double *Xref, const char *path,
                   elsa_embed_result *res);

/* Defaults of the embedding options. */
void sc_embedding_init(sc_embedding *em);

/* Readies em to embed targets of the rows sel of s: reads their examples
 * (stats/examples.h) and sets the store and --strict.  Returns an elsa
 * status; sc_embedding_close frees the examples and the embedder, also
 * after a failure. */
int sc_embedding_open(elsa_context *ctx, sc_embedding *em, const elsa_store *s,
                      const elsa_stats_selection *sel, int strict);
void sc_embedding_close(sc_embedding *em);

/* The exit code after embedding one shape: CLI_OK when r is usable, else
 * CLI_NUMERIC after saying why on stderr ("elsa CMD: the embedding ...",
 * and that nothing was written under strict). */
int sc_embed_verdict(const char *cmd, const elsa_embed_result *r, int strict);

/* cli_fail, but a usage error (with the help hint) when the library's
 * status is ELSA_EUSAGE: an option the data cannot satisfy. */
int sc_fail(const char *cmd, const elsa_context *ctx);

/* What a command's parser returns after printing --help: exit 0. */
enum { SC_HELP = -1 };

/* Parses one of SC_EMBEDDING_LONGOPTS (c, optarg) into em: CLI_OK, a usage
 * error (printed), or -1 when c is not one of them. */
int sc_embedding_option(const char *cmd, int c, const char *arg, sc_embedding *em);

/* One line of quality for a mesh: "closure 1.2e-20  rms_rel ...". */
void sc_print_quality(FILE *f, const char *label, const elsa_embed_result *r);
/* The same as a JSON object (no trailing newline). */
void sc_json_quality(FILE *f, const elsa_embed_result *r);


/* --by LABEL (repeatable) and --by-output FILE of dist and compare: the
 * retrieval scores of each distance by each label (stats/retrieval.h). */
#define SC_MAX_BY 8
#define SC_MAX_DIST 4
enum { SC_OPT_BY = 0x1002, SC_OPT_BY_OUTPUT };
#define SC_BY_LONGOPTS                                                                       \
    {"by", required_argument, NULL, SC_OPT_BY},                                              \
        {"by-output", required_argument, NULL, SC_OPT_BY_OUTPUT}
#define SC_BY_HELP                                                                           \
    "      --by LABEL         how well each distance finds rows of the same LABEL\n"         \
    "                         (repeatable): leave-one-out nearest-neighbour\n"              \
    "                         same-label rate, mean average precision (each row\n"          \
    "                         ranks the others by distance; ties count as every\n"          \
    "                         order equally likely) and the ratio of the mean\n"            \
    "                         distance between labels to the mean within; chance is\n"      \
    "                         the rate of a distance blind to the label.  Rows\n"           \
    "                         without the label take no part\n"                            \
    "      --by-output FILE   the scores as CSV (name, by, distance, nn_same, map,\n"       \
    "                         chance, within, between, ratio, queries), for\n"             \
    "                         'elsa plot bars FILE --x name --y nn_same,map'\n"

typedef struct sc_by {
    int n;
    const char *key[SC_MAX_BY];
    const char *output; /* --by-output or NULL */
} sc_by;

/* Parses SC_OPT_BY / SC_OPT_BY_OUTPUT into b: CLI_OK, a usage error
 * (printed: too many, empty, repeated), or -1 when c is neither. */
int sc_by_option(const char *cmd, int c, const char *arg, sc_by *b);
/* CLI_OK, or a usage error (printed) for --by-output without --by. */
int sc_by_check(const char *cmd, const sc_by *b);

typedef struct sc_retrieval {
    int n_by, n_dist;
    int64_t n;                           /* selected rows */
    const char *key[SC_MAX_BY];
    int32_t *group[SC_MAX_BY];           /* n group indices per key */
    const char *id[SC_MAX_DIST];         /* "edge", "procrustes" */
    const char *name[SC_MAX_DIST];       /* "edge lengths (scale-normalised)" */
    elsa_stats_retrieval_scores *scores; /* n_by x n_dist */
} sc_retrieval;

/* Reads the --by labels of the selected rows into r (before any distance
 * is computed): the exit code after printing the error (an unknown label;
 * exit 2 when no value of a label is shared by two selected rows), or
 * CLI_OK.  sc_retrieval_free frees r, also after a failure. */
int sc_retrieval_labels(const char *cmd, elsa_context *ctx, const elsa_store *s,
                        const elsa_stats_selection *sel, const sc_by *by, sc_retrieval *r);
/* Scores the n_dist n x n matrices D[d] (named ids[d] in JSON and CSV,
 * names[d] in text; the strings must outlive r) by every label. */
int sc_retrieval_score(const char *cmd, elsa_context *ctx, sc_retrieval *r, int n_dist,
                       const double *const *D, const char *const *ids,
                       const char *const *names);
/* The scores as a text table (two-space indent), as a JSON array (no
 * newline), as CSV through cli_out (an elsa status). */
void sc_retrieval_print(FILE *f, const sc_retrieval *r);
void sc_retrieval_json(FILE *f, const sc_retrieval *r);
int sc_retrieval_csv(elsa_context *ctx, const char *path, const sc_retrieval *r);
void sc_retrieval_free(sc_retrieval *r);

/* Parses an integer >= lo into *out; -1 when malformed. */
int sc_parse_int(const char *text, long lo, long *out);

#endif
