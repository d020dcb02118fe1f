/* elsa stats: which rows of a store an analysis uses (`--where key=value`,
 * `--except key=value`).
 *
 * A condition is "key=value" on a label (/shapes/labels/<key>): the rows
 * whose label is value; or "key!=value": the rows whose label is not.  The
 * value may list alternatives separated by commas ("expression=happy,angry"
 * keeps either, "subject!=s3,s7" leaves both out).  Several conditions must
 * all hold.  No condition selects every row.
 */
#ifndef ELSA_STATS_SELECTION_H
#define ELSA_STATS_SELECTION_H

#include "store/store.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Longest canonical description of a selection, NUL included. */
#define ELSA_STATS_WHERE_MAX 1024

typedef struct elsa_stats_selection {
    int64_t n;                        /* rows selected (>= 1) */
    int64_t *rows;                    /* n store rows, ascending */
    char where[ELSA_STATS_WHERE_MAX]; /* the conditions as given, joined by
                                         ';' ("" when every row is used) */
} elsa_stats_selection;

/* Selects the rows of s meeting every condition where[0..n_where-1]
 * (n_where may be 0: all rows) into *out, freed by the caller with
 * elsa_stats_selection_free.  Every value named must occur (also in a
 * "!=" condition: a misspelt value would leave nothing out).  Errors:
 * ELSA_EUSAGE n_where < 0 or where NULL, a condition without '=', with an
 * empty key or value or too long,
 * conditions together longer than ELSA_STATS_WHERE_MAX; ELSA_EINPUT an
 * unknown label key (the message lists the keys), a value no row has (the
 * message lists the values with their counts), a combination that selects
 * no row, an empty store, a damaged label; ELSA_ENOMEM. */
ELSA_API int elsa_stats_selection_alloc(elsa_context *ctx, const elsa_store *s, int n_where,
                                        const char *const *where, elsa_stats_selection **out);

/* Every row of s (elsa_stats_selection_alloc with no condition).  Errors:
 * ELSA_EINPUT an empty store, ELSA_ENOMEM. */
ELSA_API int elsa_stats_selection_all(elsa_context *ctx, const elsa_store *s,
                                      elsa_stats_selection **out);

/* The value of label key for each selected row as a group index into
 * group[0..sel->n-1]: the index of the row's value among the key's distinct
 * values in the store (sorted by strcmp, as elsa_store_label_values_alloc
 * lists them), or -1 when the row's value is "" (unset).  *n_values (may be
 * NULL) gets the number of distinct values in the store, "" included.
 * Errors: ELSA_EUSAGE NULL arguments or a malformed key; ELSA_EINPUT an
 * unknown key (the message lists the keys), a damaged label; ELSA_ENOMEM. */
ELSA_API int elsa_stats_selection_groups(elsa_context *ctx, const elsa_store *s,
                                         const elsa_stats_selection *sel, const char *key,
                                         int32_t *group, int32_t *n_values);

/* Frees *sel and sets *sel = NULL; NULL-safe. */
ELSA_API void elsa_stats_selection_free(elsa_stats_selection **sel);

/* The name of a result for an analysis: base ("mean", "pca", ...) when the
 * selection is everything, else base-<where> with '/' replaced by '_'
 * (HDF5 names cannot hold it), e.g. "mean-expression=neutral". */
ELSA_API void elsa_stats_result_name(const char *base, const elsa_stats_selection *sel,
                                     char *buf, size_t size);

#ifdef __cplusplus
}
#endif
#endif
