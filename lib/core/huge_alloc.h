/* elsa core internals: buffers on transparent huge pages.  Not installed. */
#ifndef ELSA_CORE_HUGE_ALLOC_H
#define ELSA_CORE_HUGE_ALLOC_H

#include <stddef.h>

#define ELSA_HUGE_PAGE ((size_t)2 << 20)

/* malloc(bytes), except that from ELSA_HUGE_PAGE on the block is aligned to
 * 2 MiB and its whole 2 MiB pages (and a last one nearly full) are marked
 * for transparent huge pages: a first pass over it then takes a page fault
 * per 2 MiB instead of per 4 KiB.  Not zeroed; free() releases it; NULL when
 * out of memory. */
void *elsa_huge_alloc(size_t bytes);

#endif
