/* elsa linalg: sparse symmetric positive-definite systems through CHOLMOD.
 *
 * A matrix with a fixed sparsity pattern is analysed once (fill-reducing
 * ordering, symbolic factorization) and then refactorized and solved as
 * often as its values change: the pattern of the dihedral Gauss-Newton
 * system, the frame and position Laplacians, the polish system.
 *
 * The pattern is the upper triangle (row <= col) in compressed-column form,
 * row indices sorted within each column, diagonal present in every column.
 * Values are written in pattern order into elsa_spd_values().
 * CHOLMOD's inputs are not const; this wrapper is the one place that casts.
 */
#ifndef ELSA_LINALG_SPD_H
#define ELSA_LINALG_SPD_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_spd elsa_spd;

/* Analyses the n x n upper pattern (colptr n + 1, rowind colptr[n]); both are
 * copied.  Errors: ELSA_EUSAGE for an invalid pattern (unsorted, missing
 * diagonal), ELSA_ENOMEM, ELSA_ENUMERIC if CHOLMOD fails.  The first call in
 * a process sets SuiteSparse's process-wide malloc and calloc (SuiteSparse
 * 5's SuiteSparse_config), if they are still the C library's, to wrappers
 * that put blocks of 2 MiB and more on transparent huge pages; free() still
 * releases them, and an allocator the program installed is left alone. */
ELSA_API int elsa_spd_alloc(elsa_context *ctx, int32_t n, const int32_t *colptr,
                            const int32_t *rowind, elsa_spd **out);

/* As elsa_spd_alloc for a pattern made of block x block dense blocks (block
 * divides n; unknowns b k .. b k + b - 1 form block k): the fill-reducing
 * order is found on the graph of the blocks, block^2 times smaller, and
 * keeps each block's unknowns together.  block 1 is elsa_spd_alloc.  Extra
 * error: ELSA_EUSAGE when block does not divide n. */
ELSA_API int elsa_spd_alloc_blocked(elsa_context *ctx, int32_t n, int32_t block,
                                    const int32_t *colptr, const int32_t *rowind,
                                    elsa_spd **out);

/* Fill-reducing orderings.  AUTO: METIS nested dissection when the system
 * has at least 20,000 scalar unknowns (n, whatever the block size; a blocked
 * pattern is then ordered on its n / block blocks), AMD below -- METIS
 * halves a factorization's flops
 * on large mesh graphs; AMD analyses several times faster, which pays for a
 * matrix factored once and solved a few times. */
typedef enum elsa_spd_ordering {
    ELSA_SPD_ORDER_AUTO = 0,
    ELSA_SPD_ORDER_AMD,
    ELSA_SPD_ORDER_METIS
} elsa_spd_ordering;

/* As elsa_spd_alloc_blocked with the given ordering.  *out (also of the
 * two functions above) is freed with elsa_spd_free.  Errors: ELSA_EUSAGE
 * for an unknown ordering, block < 1 or not dividing n, n < 1 or an
 * invalid pattern; ELSA_ENOMEM; ELSA_ENUMERIC if CHOLMOD fails. */
ELSA_API int elsa_spd_alloc_ordered(elsa_context *ctx, int32_t n, int32_t block,
                                    const int32_t *colptr, const int32_t *rowind,
                                    elsa_spd_ordering ordering, elsa_spd **out);

/* Frees *s and sets *s = NULL; NULL-safe. */
ELSA_API void elsa_spd_free(elsa_spd **s);

/* The nnz values in pattern order (owned by s, writable). */
ELSA_API double *elsa_spd_values(elsa_spd *s);

/* Size n and number of stored entries. */
ELSA_API int32_t elsa_spd_size(const elsa_spd *s);
ELSA_API int64_t elsa_spd_nnz(const elsa_spd *s);

/* Index in the values of entry (row, col) (either order), or -1 when it is
 * not in the pattern.  O(log column length). */
ELSA_API int64_t elsa_spd_slot(const elsa_spd *s, int32_t row, int32_t col);

/* Numeric factorization of A + shift * I.  Returns ELSA_ENUMERIC when the
 * matrix is not positive definite (the caller may raise the shift) or
 * CHOLMOD fails, ELSA_ENOMEM when CHOLMOD runs out of memory. */
ELSA_API int elsa_spd_factor(elsa_context *ctx, elsa_spd *s, double shift);

/* Solves (A + shift I) X = B for nrhs right-hand sides, B and X n x nrhs
 * column-major (X may equal B).  Requires a successful elsa_spd_factor
 * (ELSA_EUSAGE otherwise).  Errors: ELSA_ENOMEM, ELSA_ENUMERIC (CHOLMOD). */
ELSA_API int elsa_spd_solve(elsa_context *ctx, elsa_spd *s, int nrhs, const double *B, double *X);

/* Nonzeros in the Cholesky factor and floating-point operations of one
 * numeric factorization, as estimated by the analysis (for reports). */
ELSA_API int64_t elsa_spd_factor_nnz(const elsa_spd *s);
ELSA_API double elsa_spd_factor_flops(const elsa_spd *s);

/* Builds an upper pattern from n_pairs (row, col) pairs (any order, either
 * triangle, duplicates allowed; the diagonal is always added): *colptr
 * (n + 1) and *rowind, both from elsa_malloc, to be passed to
 * elsa_spd_alloc and then freed with elsa_free.  Errors: ELSA_ENOMEM. */
ELSA_API int elsa_spd_pattern(elsa_context *ctx, int32_t n, int64_t n_pairs, const int32_t *pairs,
                              int32_t **colptr, int32_t **rowind);

#ifdef __cplusplus
}
#endif
#endif
