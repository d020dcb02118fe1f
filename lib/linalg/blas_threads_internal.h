/* elsa linalg internals: OpenBLAS's thread count, set around calls that do
 * better on fewer threads.  Not installed.  Without OpenBLAS: always 1, and
 * setting it does nothing. */
#ifndef ELSA_LINALG_BLAS_THREADS_INTERNAL_H
#define ELSA_LINALG_BLAS_THREADS_INTERNAL_H

#ifdef ELSA_HAVE_OPENBLAS
void openblas_set_num_threads(int num_threads); /* OpenBLAS's own API (cblas.h) */
int openblas_get_num_threads(void);
#endif

static inline int elsa_blas_threads(void)
{
#ifdef ELSA_HAVE_OPENBLAS
    return openblas_get_num_threads();
#else
    return 1;
#endif
}

static inline void elsa_blas_threads_set(int n)
{
#ifdef ELSA_HAVE_OPENBLAS
    openblas_set_num_threads(n);
#else
    (void)n;
#endif
}

#endif
