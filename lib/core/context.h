/* elsa core: status codes, the error context and the allocator.
 *
 * Every fallible elsa function returns an int status: 0 (ELSA_OK) on success,
 * a negative ELSA_E* code on error.  The human-readable reason is kept in the
 * elsa_context passed to the call and read with elsa_context_message().
 * All errors are raised through elsa_error(), so a debugger breakpoint there
 * stops on every error in the library.
 *
 * A context is not shared between threads; use one context per thread.
 */
#ifndef ELSA_CORE_CONTEXT_H
#define ELSA_CORE_CONTEXT_H

#include <stddef.h>
#include <stdint.h>

#if defined(ELSA_BUILDING) && defined(__GNUC__)
#define ELSA_API __attribute__((visibility("default")))
#else
#define ELSA_API
#endif

#if defined(__GNUC__)
#define ELSA_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ELSA_PRINTF(a, b)
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes.  Command-line exit codes follow with elsa_exit_code(). */
enum elsa_status {
    ELSA_OK = 0,
    ELSA_EUSAGE = -1,   /* invalid argument or option from the caller */
    ELSA_EINPUT = -2,   /* bad input data: file content, lengths, topology */
    ELSA_ENUMERIC = -3, /* numerical failure: no convergence, singular system */
    ELSA_EIO = -4,      /* file system, HDF5 or OpenMesh I/O failure */
    ELSA_ENOMEM = -5    /* out of memory (or an injected allocation failure) */
};

typedef struct elsa_context elsa_context;

/* A new context with no error set.  Returns NULL only when out of memory. */
ELSA_API elsa_context *elsa_context_alloc(void);

/* Frees *ctx and sets *ctx to NULL.  NULL-safe: elsa_context_free(NULL) and
 * a NULL *ctx are harmless no-ops. */
ELSA_API void elsa_context_free(elsa_context **ctx);

/* Records status and a printf-formatted message in ctx (ctx may be NULL, then
 * only the status is returned) and returns status, so callers can write
 * `return elsa_error(ctx, ELSA_EINPUT, "face %d: ...", f);`.  The message is
 * truncated to 1023 bytes. */
ELSA_API int elsa_error(elsa_context *ctx, int status, const char *fmt, ...)
    ELSA_PRINTF(3, 4);

/* Puts a printf-formatted prefix in front of the current message, e.g. the
 * file name once the caller knows it: elsa_error_prefix(ctx, "%s: ", path).
 * Returns the current status. */
ELSA_API int elsa_error_prefix(elsa_context *ctx, const char *fmt, ...)
    ELSA_PRINTF(2, 3);

/* The message of the last error ("" when none).  Owned by ctx, valid until the
 * next call that changes the context.  NULL ctx gives "". */
ELSA_API const char *elsa_context_message(const elsa_context *ctx);

/* The status of the last error (ELSA_OK when none). */
ELSA_API int elsa_context_status(const elsa_context *ctx);

/* Clears the error state of ctx. */
ELSA_API void elsa_context_clear(elsa_context *ctx);

/* Zeroed allocation of n * size bytes through ctx, checked for overflow.
 * On failure returns NULL and sets ELSA_ENOMEM in ctx.  n == 0 returns a
 * valid unique pointer.  Release with elsa_free(). */
ELSA_API void *elsa_malloc(elsa_context *ctx, size_t n, size_t size);

/* As elsa_malloc, for buffers of megabytes that are worked through at
 * once: from 2 MiB on they are aligned to 2 MiB and their whole 2 MiB
 * blocks (and a last one nearly full) marked for transparent huge pages
 * (madvise MADV_HUGEPAGE, where the kernel has them), so that a first pass
 * over the buffer takes one page fault per 2 MiB instead of one per 4 KiB.
 * The one large-buffer allocator of elsa (linalg/spd.c hands CHOLMOD's
 * blocks to it with ctx NULL).  Release with elsa_free(). */
ELSA_API void *elsa_malloc_large(elsa_context *ctx, size_t n, size_t size);

/* Resizes p (from elsa_malloc) to n * size bytes; on failure returns NULL,
 * leaves p valid and sets ELSA_ENOMEM.  New bytes are not zeroed. */
ELSA_API void *elsa_realloc(elsa_context *ctx, void *p, size_t n, size_t size);

/* Frees memory from elsa_malloc/elsa_realloc.  NULL-safe. */
ELSA_API void elsa_free(void *p);

/* Fault injection for tests: the n-th allocation through ctx from now on
 * fails (n >= 1), and every one after it while `sticky` is nonzero.
 * n == 0 switches injection off.  Returns the number of allocations made
 * through ctx since the last call (useful to size a fault-injection loop). */
ELSA_API long elsa_context_fail_allocation(elsa_context *ctx, long n, int sticky);

/* A short name for a status code: "ok", "usage", "input", "numeric", "io",
 * "memory". */
ELSA_API const char *elsa_status_name(int status);

/* The command-line exit code for a status (DESIGN.md section 6):
 * 0 ok, 1 usage, 2 bad input, 3 numerical failure, 4 I/O or memory. */
ELSA_API int elsa_exit_code(int status);

/* Monotonic wall-clock time in seconds (for the timings in reports). */
ELSA_API double elsa_now(void);

/* The library version string, e.g. "0.1.0". */
ELSA_API const char *elsa_version(void);

#ifdef __cplusplus
}
#endif
#endif
