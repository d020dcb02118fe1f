/* elsa stats: how well a distance matrix retrieves rows of the same label
 * (leave-one-out nearest-neighbour retrieval, mean average precision and
 * the between/within ratio of mean distances).
 *
 * Each row i with label[i] >= 0 takes part; a row with label[i] < 0
 * (unlabelled) takes no part at all: it is neither a query, nor retrieved,
 * nor in any pair.  A query is a row that shares its label with at least
 * one other row; the others of the same label are its relevant rows.  For
 * query i every other participating row is ranked by D[i n + j], nearest
 * first; then
 *   nn_same   1 when the nearest row shares i's label;
 *   AP        the average precision: the mean over the relevant rows of
 *             the fraction of relevant rows among the rows ranked up to
 *             and including it (1 when every relevant row comes first).
 * Ties in distance are neither broken by index nor left to the sort: each
 * order of tied rows counts as equally likely, and both measures are their
 * expected value over those orders (McSherry and Najork, "Computing
 * information retrieval performance measures efficiently in the presence
 * of tied scores", ECIR 2008).  For a tied group of m rows of which r are
 * relevant, after N rows of which R were relevant, the group adds to the
 * precision sum
 *   sum_{k=1..m} (r / m) (R + 1 + (k - 1)(r - 1) / (m - 1)) / (N + k)
 * ((r - 1) / (m - 1) read as 0 when m = 1), and the nearest row is
 * relevant with probability r / m when the group comes first.
 * nn_rate and map average over the queries; chance is the mean over the
 * queries of (relevant rows) / (other participating rows), the nn_rate
 * expected of a distance that knows nothing of the labels (and close to
 * its map).  within and between are the mean distances D[i n + j], i < j,
 * over the pairs of participating rows with the same and with different
 * labels; ratio = between / within.
 */
#ifndef ELSA_STATS_RETRIEVAL_H
#define ELSA_STATS_RETRIEVAL_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_stats_retrieval_scores {
    int64_t rows;           /* participating rows (label >= 0) */
    int64_t groups;         /* distinct labels among them */
    int64_t queries;        /* rows sharing their label with another row */
    int64_t singletons;     /* rows alone in their label: not queries */
    double nn_same;         /* expected count of queries whose nearest row
                             * shares their label (a tie shares it out) */
    double nn_rate;         /* nn_same / queries; NaN without queries */
    double map;             /* mean average precision; NaN without queries */
    double chance;          /* see above; NaN without queries */
    int64_t within_pairs, between_pairs;
    double within, between; /* mean distances; NaN without such pairs */
    double ratio;           /* between / within: NaN when either is NaN,
                             * +inf when within is 0 and between is not */
} elsa_stats_retrieval_scores;

/* Retrieval scores of the n x n distance matrix D (row-major; only the
 * off-diagonal entries between participating rows are read, and for the
 * pairs only those with i < j) for the labels label[0..n-1] (any integers;
 * equal means the same label, < 0 unlabelled).  Every label distinct (no
 * query) is no error: the query measures are NaN and queries 0.  Works in
 * O(n^2 log n) time and O(n) extra memory.
 * Errors: ELSA_EUSAGE (n < 2, NULL pointers), ELSA_EINPUT (an entry read
 * that is negative, NaN or infinite: the message names it), ELSA_ENOMEM. */
ELSA_API int elsa_stats_retrieval(elsa_context *ctx, int64_t n, const double *D,
                                  const int32_t *label, elsa_stats_retrieval_scores *out);

#ifdef __cplusplus
}
#endif
#endif
