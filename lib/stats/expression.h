/* elsa stats: the average expression change (the paper's section 4,
 * Fig. 10).
 *
 * Rows are grouped into subjects by the label pair_by (e.g. subject =
 * s0042); within a subject the label key (e.g. expression) picks the `from`
 * rows and the `to` rows.  For every subject with both,
 *   d_s = mean(to rows' lengths) - mean(from rows' lengths),
 * and the result is delta = mean_s d_s (E).  Added to the mean of the
 * subjects' `from` shapes it realises the average expression; added to one
 * subject's `from` shape it gives that person the expression.  Bending
 * angles follow for the initial guess: the wrapped difference of the first
 * `to` and `from` rows' angles, averaged over the subjects, and the circular
 * mean (stats/mean.h) of the first `from` rows.  Subjects lacking either
 * label (and rows without a pair_by label) are listed, never silently
 * dropped.
 */
#ifndef ELSA_STATS_EXPRESSION_H
#define ELSA_STATS_EXPRESSION_H

#include "store/store.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_stats_expression_options {
    const char *pair_by; /* label naming the subject (default "subject") */
    const char *key;     /* label naming the expression (default "expression") */
    const char *from;    /* e.g. "neutral" (required) */
    const char *to;      /* e.g. "happy" (required) */
    int n_where;         /* the rows used: those meeting where[0..n_where-1] */
    const char *const *where; /* (stats/selection.h: "key=value", "key!=value";
                               * default 0, NULL: every row) */
} elsa_stats_expression_options;

/* The documented defaults (from and to NULL: the caller sets them; no
 * where conditions). */
ELSA_API elsa_stats_expression_options elsa_stats_expression_options_default(void);

typedef struct elsa_stats_expression {
    int32_t E;
    int64_t n_pairs;          /* subjects used */
    char **subjects;          /* n_pairs names, sorted */
    int64_t *from_row;        /* n_pairs: each subject's first `from` row */
    int64_t *to_row;          /* n_pairs: first `to` row */
    int64_t multiple;         /* subjects with more than one from or to row (averaged) */
    double *delta;            /* E: mean over subjects of to - from lengths */
    double *delta_sd;         /* E: its standard deviation over subjects (0 when 1) */
    double *bending_delta;    /* E: mean wrapped angle change, NaN on boundary */
    double *from_mean;        /* E: mean of the subjects' from lengths */
    double *from_bending;     /* E: circular mean of their from angles */
    int64_t n_skipped;        /* subjects lacking from or to */
    char **skipped;           /* n_skipped names */
    char **skipped_reason;    /* n_skipped: "no 'happy' row", ... */
    int64_t unlabelled;       /* from/to rows with an empty pair_by label */
} elsa_stats_expression;

/* Computes the expression change into *out, freed by the caller with
 * elsa_stats_expression_free (pair_by and key NULL: their defaults), over
 * the rows meeting opts->where.  Errors: ELSA_EUSAGE opts NULL, from/to
 * missing, equal or listing several values (a ','), a malformed or too many
 * where conditions (at most 63); ELSA_EINPUT unknown label key or value,
 * also of a where condition, or a selection leaving no from or to row
 * (the message lists
 * what there is), no subject with both labels (the message lists the
 * skipped), an empty store, the store's read errors; ELSA_ENOMEM. */
ELSA_API int elsa_stats_expression_run(elsa_context *ctx, const elsa_store *s,
                                       const elsa_stats_expression_options *opts,
                                       elsa_stats_expression **out);

/* Frees *x and sets *x = NULL; NULL-safe. */
ELSA_API void elsa_stats_expression_free(elsa_stats_expression **x);

/* One subject's `from` shape: the mean of its from rows' lengths into L
 * (E), the first from row's angles into beta (E, may be NULL), that row in
 * *row (may be NULL).  opts and opts->from must be given; opts->where is
 * not applied (a subject left out of the change can take it).  Errors:
 * ELSA_EINPUT when the subject has no from row (or the store's read
 * errors), ELSA_EUSAGE an empty subject (as elsa_stats_selection_alloc),
 * ELSA_ENOMEM. */
ELSA_API int elsa_stats_expression_subject(elsa_context *ctx, const elsa_store *s,
                                           const elsa_stats_expression_options *opts,
                                           const char *subject, double *L, double *beta,
                                           int64_t *row);

/* A reference mesh for realising base + factor delta: the positions of
 * base_row (a subject's from row; -1: the mean of the subjects' first from
 * rows, each rigidly aligned to the first subject's) plus factor times the
 * mean over subjects of the vertex displacement to - from, each subject's
 * displacement rotated into the base by the rigid fit of its from row.  It
 * is the vertex-space counterpart of the edge-length target: the embedder's
 * reference and second polish start (embed/embedder.h, retry_threshold).
 * X: V x 3 out.  Errors: from the store, ELSA_ENOMEM. */
ELSA_API int elsa_stats_expression_reference(elsa_context *ctx, const elsa_store *s,
                                             const elsa_stats_expression *x, int64_t base_row,
                                             double factor, double *X);

/* The lengths and bending angles of a base shape plus factor times the
 * change: L[e] = base[e] + factor delta[e] (E), and where beta[e] is not
 * NaN (a boundary edge keeps NaN) beta[e] + factor bending_delta[e], wrapped
 * to the representative nearest 0 (interp/combine.h), in place.  base and
 * beta are the mean from shape (x->from_mean, a copy of x->from_bending) or
 * one subject's (elsa_stats_expression_subject); L may be base. */
ELSA_API void elsa_stats_expression_realise(const elsa_stats_expression *x, const double *base,
                                            double factor, double *L, double *beta);

/* The default result name of the change: "expr-FROM-TO", then the where
 * conditions joined by ';' after a '-' (as elsa_stats_result_name joins a
 * selection's), with '/' replaced by '_' (labels may hold it, an HDF5 name
 * may not), e.g. "expr-neutral-happy-subject!=s3".  Cut to size - 1 bytes. */
ELSA_API void elsa_stats_expression_name(const elsa_stats_expression_options *opts, char *buf,
                                         size_t size);

#ifdef __cplusplus
}
#endif
#endif
