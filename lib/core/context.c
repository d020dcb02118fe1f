/* elsa core: error context and allocator. */
#include "core/context.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

/* The transparent huge page size of x86-64 and arm64 (4 KiB base pages). */
#define HUGE_PAGE ((size_t)2 << 20)

#define ELSA_MESSAGE_SIZE 1024

struct elsa_context {
    int status;
    char message[ELSA_MESSAGE_SIZE];
    long allocations;  /* allocations since the last fail_allocation call */
    long fail_at;      /* 0 = off; else the allocation number that fails */
    int fail_sticky;
};

elsa_context *elsa_context_alloc(void)
{
    return calloc(1, sizeof(elsa_context));
}

void elsa_context_free(elsa_context **ctx)
{
    if (!ctx || !*ctx)
        return;
    free(*ctx);
    *ctx = NULL;
}

int elsa_error(elsa_context *ctx, int status, const char *fmt, ...)
{
    if (!ctx)
        return status;
    ctx->status = status;
    /* through a copy: an argument may be the context's own message */
    char text[ELSA_MESSAGE_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    memcpy(ctx->message, text, sizeof text);
    return status;
}

int elsa_error_prefix(elsa_context *ctx, const char *fmt, ...)
{
    if (!ctx)
        return ELSA_OK;
    char prefix[ELSA_MESSAGE_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    /* prefix + message, cut to the buffer size */
    char joined[ELSA_MESSAGE_SIZE];
    size_t np = strlen(prefix), nm = strlen(ctx->message);
    if (np > sizeof joined - 1)
        np = sizeof joined - 1;
    if (nm > sizeof joined - 1 - np)
        nm = sizeof joined - 1 - np;
    memcpy(joined, prefix, np);
    memcpy(joined + np, ctx->message, nm);
    joined[np + nm] = '\0';
    memcpy(ctx->message, joined, np + nm + 1);
    return ctx->status;
}

const char *elsa_context_message(const elsa_context *ctx)
{
    return ctx ? ctx->message : "";
}

int elsa_context_status(const elsa_context *ctx)
{
    return ctx ? ctx->status : ELSA_OK;
}

void elsa_context_clear(elsa_context *ctx)
{
    if (!ctx)
        return;
    ctx->status = ELSA_OK;
    ctx->message[0] = '\0';
}

/* True when the injected failure fires for this allocation. */
static int injected_failure(elsa_context *ctx)
{
    if (!ctx)
        return 0;
    ctx->allocations++;
    if (ctx->fail_at <= 0)
        return 0;
    if (ctx->allocations == ctx->fail_at)
        return 1;
    return ctx->fail_sticky && ctx->allocations > ctx->fail_at;
}

void *elsa_malloc(elsa_context *ctx, size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) {
        elsa_error(ctx, ELSA_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
        return NULL;
    }
    void *p = injected_failure(ctx) ? NULL : calloc(n ? n : 1, size ? size : 1);
    if (!p)
        elsa_error(ctx, ELSA_ENOMEM, "out of memory allocating %zu bytes", n * size);
    return p;
}

/* malloc(bytes), except that from HUGE_PAGE on the block is aligned to 2 MiB
 * and its whole 2 MiB pages are marked for transparent huge pages.  Not
 * zeroed; free() releases it; NULL when out of memory. */
static void *huge_alloc(size_t bytes)
{
    const size_t huge = HUGE_PAGE;
    if (bytes < huge)
        return malloc(bytes ? bytes : 1);
    /* whole huge pages: one more at the end when it is nearly full, else the
     * tail stays in small pages (a huge page resident for a few bytes of it
     * would count against the memory the buffer may take) */
    size_t marked = bytes / huge * huge;
    if (bytes - marked > huge - bytes / 16 && marked <= SIZE_MAX - huge)
        marked += huge;
    void *p = NULL;
    if (posix_memalign(&p, huge, marked > bytes ? marked : bytes) != 0)
        return NULL;
#ifdef MADV_HUGEPAGE
    (void)madvise(p, marked, MADV_HUGEPAGE);
#endif
    return p;
}

void *elsa_malloc_large(elsa_context *ctx, size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) {
        elsa_error(ctx, ELSA_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
        return NULL;
    }
    const size_t bytes = n * size;
    if (bytes < HUGE_PAGE)
        return elsa_malloc(ctx, n, size);
    void *p = injected_failure(ctx) ? NULL : huge_alloc(bytes);
    if (!p) {
        elsa_error(ctx, ELSA_ENOMEM, "out of memory allocating %zu bytes", bytes);
        return NULL;
    }
    memset(p, 0, bytes);
    return p;
}

void *elsa_realloc(elsa_context *ctx, void *p, size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) {
        elsa_error(ctx, ELSA_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
        return NULL;
    }
    size_t bytes = (n && size) ? n * size : 1;
    void *q = injected_failure(ctx) ? NULL : realloc(p, bytes);
    if (!q)
        elsa_error(ctx, ELSA_ENOMEM, "out of memory allocating %zu bytes", bytes);
    return q;
}

void elsa_free(void *p)
{
    free(p);
}

long elsa_context_fail_allocation(elsa_context *ctx, long n, int sticky)
{
    if (!ctx)
        return 0;
    long made = ctx->allocations;
    ctx->allocations = 0;
    ctx->fail_at = n > 0 ? n : 0;
    ctx->fail_sticky = sticky;
    return made;
}

const char *elsa_status_name(int status)
{
    switch (status) {
    case ELSA_OK: return "ok";
    case ELSA_EUSAGE: return "usage";
    case ELSA_EINPUT: return "input";
    case ELSA_ENUMERIC: return "numeric";
    case ELSA_EIO: return "io";
    case ELSA_ENOMEM: return "memory";
    default: return "unknown";
    }
}

int elsa_exit_code(int status)
{
    switch (status) {
    case ELSA_OK: return 0;
    case ELSA_EUSAGE: return 1;
    case ELSA_EINPUT: return 2;
    case ELSA_ENUMERIC: return 3;
    default: return 4;
    }
}

const char *elsa_version(void)
{
    return ELSA_VERSION;
}

double elsa_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
