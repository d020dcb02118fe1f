/* elsa linalg: CHOLMOD wrapper for SPD systems with a fixed pattern. */
#include "linalg/spd.h"

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

#ifdef ELSA_HAVE_OPENMP
#include <omp.h>
#endif
#include "linalg/blas_threads_internal.h"

#include <pthread.h>
#include <stdint.h>
#include <SuiteSparse_config.h>

/* Systems at least this large are ordered by METIS, smaller ones by AMD. */
#define ELSA_SPD_METIS_SIZE 20000

struct elsa_spd {
    cholmod_common cm;
    int metis; /* the ordering: METIS (else AMD) */
    cholmod_sparse *A;
    cholmod_factor *L;
    cholmod_dense *B, *X, *Y, *E; /* solve workspaces (cholmod_solve2) */
    int32_t n;
    int factored;
    double lnz, flops; /* of the analysis: factor nonzeros and flop count */
};

static int cholmod_failure(elsa_context *ctx, const elsa_spd *s, const char *what)
{
    int st = s->cm.status;
    if (st == CHOLMOD_OUT_OF_MEMORY)
        return elsa_error(ctx, ELSA_ENOMEM, "CHOLMOD ran out of memory in %s", what);
    return elsa_error(ctx, ELSA_ENUMERIC, "CHOLMOD failed in %s (status %d)", what, st);
}

/* The fill-reducing order of a pattern made of b x b blocks, found on the
 * (n / b) x (n / b) graph of the blocks and expanded (each block's b
 * unknowns stay together, in order): METIS then orders a graph with b^2
 * fewer edges.  perm: n entries.  s->metis picks METIS or AMD as for the
 * whole system. */
static int block_order(elsa_context *ctx, elsa_spd *s, int32_t b, const int32_t *colptr,
                       const int32_t *rowind, int *perm)
{
    const int32_t n = s->n, m = n / b;
    int64_t npairs = 0;
    for (int32_t j = 0; j < n; j += b) /* the first column of each block column suffices */
        npairs += colptr[j + 1] - colptr[j];
    int32_t *pairs = elsa_malloc(ctx, (size_t)(npairs > 0 ? npairs : 1) * 2, sizeof *pairs);
    if (!pairs)
        return ELSA_ENOMEM;
    npairs = 0;
    for (int32_t j = 0; j < n; j += b)
        for (int32_t q = colptr[j]; q < colptr[j + 1]; q++) {
            pairs[2 * npairs] = rowind[q] / b;
            pairs[2 * npairs + 1] = j / b;
            npairs++;
        }
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, m, npairs, pairs, &cp, &ri);
    elsa_free(pairs);
    cholmod_sparse *C = NULL;
    int *pm = NULL;
    if (!rc) {
        C = cholmod_allocate_sparse((size_t)m, (size_t)m, (size_t)cp[m], 1, 1, 1, CHOLMOD_PATTERN,
                                    &s->cm);
        pm = elsa_malloc(ctx, (size_t)m, sizeof *pm);
        rc = C && pm ? ELSA_OK : ELSA_ENOMEM;
    }
    if (!rc) {
        int *Cp = C->p, *Ci = C->i;
        for (int32_t j = 0; j <= m; j++)
            Cp[j] = cp[j];
        for (int32_t q = 0; q < cp[m]; q++)
            Ci[q] = ri[q];
        int ok = s->metis ? cholmod_metis(C, NULL, 0, 0, pm, &s->cm)
                          : cholmod_amd(C, NULL, 0, pm, &s->cm);
        if (!ok)
            rc = cholmod_failure(ctx, s, "block ordering");
    }
    for (int32_t k = 0; k < m && !rc; k++)
        for (int32_t c = 0; c < b; c++)
            perm[b * k + c] = b * pm[k] + c;
    cholmod_free_sparse(&C, &s->cm);
    elsa_free(pm);
    elsa_free(cp);
    elsa_free(ri);
    return rc;
}

/* CHOLMOD's factors and workspaces are the largest memory of an embedding,
 * and every 4 KiB page of them faults on first touch.  SuiteSparse 5
 * allocates through the process-wide SuiteSparse_config; while that is still
 * the C library's malloc and calloc, elsa puts elsa_malloc_large in their
 * place, which hands blocks of 2 MiB and more to transparent huge pages (its
 * blocks are zeroed, so one wrapper serves both; free() still releases
 * everything, realloc is untouched).  A program that installed its own
 * allocator keeps it. */
static void *spd_malloc(size_t bytes)
{
    return elsa_malloc_large(NULL, bytes, 1);
}

static void *spd_calloc(size_t n, size_t size)
{
    return elsa_malloc_large(NULL, n, size);
}

static void spd_allocator_install(void)
{
#if SUITESPARSE_MAIN_VERSION < 7
    if (SuiteSparse_config.malloc_func == malloc && SuiteSparse_config.calloc_func == calloc) {
        SuiteSparse_config.malloc_func = spd_malloc;
        SuiteSparse_config.calloc_func = spd_calloc;
    }
#endif
}

int elsa_spd_alloc(elsa_context *ctx, int32_t n, const int32_t *colptr, const int32_t *rowind,
                   elsa_spd **out)
{
    return elsa_spd_alloc_blocked(ctx, n, 1, colptr, rowind, out);
}

int elsa_spd_alloc_blocked(elsa_context *ctx, int32_t n, int32_t block, const int32_t *colptr,
                           const int32_t *rowind, elsa_spd **out)
{
    return elsa_spd_alloc_ordered(ctx, n, block, colptr, rowind, ELSA_SPD_ORDER_AUTO, out);
}

int elsa_spd_alloc_ordered(elsa_context *ctx, int32_t n, int32_t block, const int32_t *colptr,
                           const int32_t *rowind, elsa_spd_ordering ordering, elsa_spd **out)
{
    if (ordering != ELSA_SPD_ORDER_AUTO && ordering != ELSA_SPD_ORDER_AMD &&
        ordering != ELSA_SPD_ORDER_METIS)
        return elsa_error(ctx, ELSA_EUSAGE, "spd: unknown ordering %d", (int)ordering);
    if (block < 1 || (n > 0 && n % block))
        return elsa_error(ctx, ELSA_EUSAGE, "spd: block size %d does not divide n = %d", block,
                          n);
    if (n <= 0 || colptr[0] != 0)
        return elsa_error(ctx, ELSA_EUSAGE, "spd: invalid pattern size %d", n);
    for (int32_t j = 0; j < n; j++) {
        int32_t p0 = colptr[j], p1 = colptr[j + 1];
        if (p1 <= p0 || rowind[p1 - 1] != j)
            return elsa_error(ctx, ELSA_EUSAGE, "spd: column %d lacks its diagonal", j);
        for (int32_t p = p0 + 1; p < p1; p++)
            if (rowind[p] <= rowind[p - 1] || rowind[p] > j)
                return elsa_error(ctx, ELSA_EUSAGE, "spd: column %d is not sorted upper", j);
    }
    elsa_spd *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return ELSA_ENOMEM;
    static pthread_once_t allocator = PTHREAD_ONCE_INIT;
    pthread_once(&allocator, spd_allocator_install);
    cholmod_start(&s->cm);
    s->cm.print = 0;           /* errors come back as elsa messages */
    s->cm.error_handler = NULL;
    /* One ordering, not CHOLMOD's default of trying several: AMD for small
     * systems, METIS nested dissection for large ones, where it halves the
     * factorization's flops on mesh graphs (measured: 2.3 vs 5.6 GFlop on
     * the dihedral system of a 41k-vertex sphere). */
    s->cm.nmethods = 1;
    s->metis = ordering == ELSA_SPD_ORDER_METIS ||
               (ordering == ELSA_SPD_ORDER_AUTO && n >= ELSA_SPD_METIS_SIZE);
    s->cm.method[0].ordering = s->metis ? CHOLMOD_METIS : CHOLMOD_AMD;
    s->cm.postorder = 1;
    /* LL' also for simplicial factors: an LDL' of an indefinite matrix
     * "succeeds", and callers rely on ELSA_ENUMERIC to raise their shift */
    s->cm.final_ll = 1;
    /* Coarser supernodes than CHOLMOD's {4, 16, 48}: every supernode costs
     * an OpenMP region (serial_begin) and small BLAS calls, so fewer, larger
     * supernodes make the dihedral solves markedly faster, with the same
     * iterates. */
    s->cm.nrelax[0] = 16;
    s->cm.nrelax[1] = 64;
    s->cm.nrelax[2] = 256;
    s->n = n;
    size_t nnz = (size_t)colptr[n];
    s->A = cholmod_allocate_sparse((size_t)n, (size_t)n, nnz, 1, 1, 1, CHOLMOD_REAL, &s->cm);
    if (!s->A) {
        int rc = cholmod_failure(ctx, s, "allocation");
        elsa_spd_free(&s);
        return rc;
    }
    int *cp = s->A->p, *ri = s->A->i;
    for (int32_t j = 0; j <= n; j++)
        cp[j] = colptr[j];
    for (size_t p = 0; p < nnz; p++)
        ri[p] = rowind[p];
    /* Symbolic analysis on the pattern; values are filled later. */
    memset(s->A->x, 0, nnz * sizeof(double));
    for (int32_t j = 0; j < n; j++)
        ((double *)s->A->x)[colptr[j + 1] - 1] = 1.0;
    int *perm = NULL;
    if (block > 1) {
        perm = elsa_malloc(ctx, (size_t)n, sizeof *perm);
        int rc = perm ? block_order(ctx, s, block, colptr, rowind, perm) : ELSA_ENOMEM;
        if (rc) {
            elsa_free(perm);
            elsa_spd_free(&s);
            return rc;
        }
        s->cm.method[0].ordering = CHOLMOD_GIVEN;
    }
    s->L = cholmod_analyze_p(s->A, perm, NULL, 0, &s->cm);
    elsa_free(perm);
    if (!s->L) {
        int rc = cholmod_failure(ctx, s, "analysis");
        elsa_spd_free(&s);
        return rc;
    }
    s->lnz = s->cm.lnz;
    s->flops = s->cm.fl;
    *out = s;
    return ELSA_OK;
}

void elsa_spd_free(elsa_spd **s)
{
    if (!s || !*s)
        return;
    elsa_spd *p = *s;
    cholmod_free_dense(&p->B, &p->cm);
    cholmod_free_dense(&p->X, &p->cm);
    cholmod_free_dense(&p->Y, &p->cm);
    cholmod_free_dense(&p->E, &p->cm);
    cholmod_free_factor(&p->L, &p->cm);
    cholmod_free_sparse(&p->A, &p->cm);
    cholmod_finish(&p->cm);
    elsa_free(p);
    *s = NULL;
}

double *elsa_spd_values(elsa_spd *s)
{
    return s->A->x;
}

int32_t elsa_spd_size(const elsa_spd *s)
{
    return s->n;
}

int64_t elsa_spd_nnz(const elsa_spd *s)
{
    return ((const int *)s->A->p)[s->n];
}

int64_t elsa_spd_slot(const elsa_spd *s, int32_t row, int32_t col)
{
    if (row > col) {
        int32_t t = row;
        row = col;
        col = t;
    }
    if (row < 0 || col >= s->n)
        return -1;
    const int *cp = s->A->p, *ri = s->A->i;
    int lo = cp[col], hi = cp[col + 1] - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2;
        if (ri[mid] == row)
            return mid;
        if (ri[mid] < row)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* Debian's CHOLMOD runs its supernodal loops on a compile-time 4 OpenMP
 * threads (CHOLMOD_OMP_NUM_THREADS), whatever OMP_NUM_THREADS says, and
 * OpenBLAS runs its own threads beneath: on a machine with few cores the
 * handshakes (futex calls by the million in a sequence) cost more than
 * they bring.  So factorizations and solves run on the calling thread
 * alone: no active OpenMP level (max-active-levels 0 makes every region a
 * team of one, a num_threads clause too, and, unlike capping dynamic teams,
 * costs no getloadavg and sched_getaffinity calls per region), OpenBLAS at
 * one thread; the caller's settings (the calling thread's own) are restored
 * afterwards.  Each region still wakes its barrier (a futex call), which
 * only fewer, larger supernodes reduce (nrelax above). */
typedef struct serial_guard {
    int omp_levels, blas_threads;
} serial_guard;

static serial_guard serial_begin(void)
{
    serial_guard g = {0, 0};
#ifdef ELSA_HAVE_OPENMP
    g.omp_levels = omp_get_max_active_levels();
    omp_set_max_active_levels(0);
#endif
    g.blas_threads = elsa_blas_threads();
    elsa_blas_threads_set(1);
    return g;
}

static void serial_end(const serial_guard *g)
{
    (void)g;
#ifdef ELSA_HAVE_OPENMP
    omp_set_max_active_levels(g->omp_levels);
#endif
    elsa_blas_threads_set(g->blas_threads);
}

int elsa_spd_factor(elsa_context *ctx, elsa_spd *s, double shift)
{
    double beta[2] = {shift, 0};
    s->factored = 0;
    serial_guard g = serial_begin();
    int ok = cholmod_factorize_p(s->A, beta, NULL, 0, s->L, &s->cm);
    serial_end(&g);
    if (!ok || s->cm.status == CHOLMOD_OUT_OF_MEMORY)
        return cholmod_failure(ctx, s, "factorization");
    if (s->cm.status == CHOLMOD_NOT_POSDEF || s->L->minor < s->L->n)
        return elsa_error(ctx, ELSA_ENUMERIC,
                          "matrix not positive definite (pivot %zu of %zu, shift %g)",
                          (size_t)s->L->minor, (size_t)s->L->n, shift);
    s->factored = 1;
    return ELSA_OK;
}

int elsa_spd_solve(elsa_context *ctx, elsa_spd *s, int nrhs, const double *B, double *X)
{
    if (!s->factored)
        return elsa_error(ctx, ELSA_EUSAGE, "spd: solve before a successful factorization");
    if (!s->B || (int)s->B->ncol != nrhs) {
        cholmod_free_dense(&s->B, &s->cm);
        s->B = cholmod_allocate_dense((size_t)s->n, (size_t)nrhs, (size_t)s->n, CHOLMOD_REAL, &s->cm);
        if (!s->B)
            return cholmod_failure(ctx, s, "solve allocation");
    }
    memcpy(s->B->x, B, sizeof(double) * (size_t)s->n * (size_t)nrhs);
    serial_guard g = serial_begin();
    int ok = cholmod_solve2(CHOLMOD_A, s->L, s->B, NULL, &s->X, NULL, &s->Y, &s->E, &s->cm);
    serial_end(&g);
    if (!ok)
        return cholmod_failure(ctx, s, "solve");
    memcpy(X, s->X->x, sizeof(double) * (size_t)s->n * (size_t)nrhs);
    return ELSA_OK;
}

int64_t elsa_spd_factor_nnz(const elsa_spd *s)
{
    return (int64_t)s->lnz;
}

double elsa_spd_factor_flops(const elsa_spd *s)
{
    return s->flops;
}

/* Sorts r[0..n-1] ascending (a column's rows: a few dozen). */
static void rows_sort(int32_t *r, int32_t n)
{
    for (int32_t i = 1; i < n; i++) {
        int32_t v = r[i], j = i;
        for (; j > 0 && r[j - 1] > v; j--)
            r[j] = r[j - 1];
        r[j] = v;
    }
}

int elsa_spd_pattern(elsa_context *ctx, int32_t n, int64_t n_pairs, const int32_t *pairs,
                     int32_t **colptr, int32_t **rowind)
{
    /* a counting sort by column, then each column's rows sorted and made
     * unique: linear in the pairs (a comparison sort of the pairs took a
     * third of a second at 58k vertices) */
    const int64_t m = n_pairs + n;
    int64_t *start = elsa_malloc(ctx, (size_t)n + 1, sizeof *start);
    int32_t *rows = elsa_malloc(ctx, (size_t)m, sizeof *rows);
    int32_t *cp = elsa_malloc(ctx, (size_t)n + 1, sizeof *cp);
    if (!start || !rows || !cp) {
        elsa_free(start);
        elsa_free(rows);
        elsa_free(cp);
        return ELSA_ENOMEM;
    }
    for (int64_t k = 0; k < n_pairs; k++) {
        int32_t a = pairs[2 * k], b = pairs[2 * k + 1];
        start[(a < b ? b : a) + 1]++;
    }
    for (int32_t j = 0; j < n; j++)
        start[j + 1] += start[j] + 1; /* + the diagonal */
    /* start[j] advances as column j fills: at the end it is where column j
     * ends (and j + 1 begins) */
    for (int32_t j = 0; j < n; j++)
        rows[start[j]++] = j;
    for (int64_t k = 0; k < n_pairs; k++) {
        int32_t a = pairs[2 * k], b = pairs[2 * k + 1];
        rows[start[a < b ? b : a]++] = a < b ? a : b; /* row <= col */
    }
    int64_t u = 0, begin = 0;
    for (int32_t j = 0; j < n; j++) {
        const int64_t end = start[j];
        int32_t *r = rows + begin;
        const int32_t c = (int32_t)(end - begin);
        rows_sort(r, c);
        cp[j] = (int32_t)u;
        for (int32_t q = 0; q < c; q++)
            if (q == 0 || r[q] != r[q - 1])
                rows[u++] = r[q];
        begin = end;
    }
    cp[n] = (int32_t)u;
    elsa_free(start);
    int32_t *ri = elsa_realloc(ctx, rows, (size_t)(u > 0 ? u : 1), sizeof *ri);
    if (!ri) {
        elsa_free(rows);
        elsa_free(cp);
        return ELSA_ENOMEM;
    }
    *colptr = cp;
    *rowind = ri;
    return ELSA_OK;
}

