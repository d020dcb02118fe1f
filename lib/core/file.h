/* elsa core: temporary files for atomic output (write, then rename), and
 * whole positioned reads and writes. */
#ifndef ELSA_CORE_FILE_H
#define ELSA_CORE_FILE_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

/* mkstemp(name) -- name ends in XXXXXX and is rewritten -- but the file gets
 * the permissions a newly created file would (0666 less the umask), not
 * mkstemp's 0600, so that renaming it over the target gives an ordinary
 * file.  Returns the descriptor, or -1 with errno set. */
ELSA_API int elsa_file_temp(char *name);

/* pread / pwrite of all len bytes at offset off, retrying short transfers
 * and EINTR.  Returns 0, or -1 with errno set (0 for end of file). */
ELSA_API int elsa_file_pread_full(int fd, void *buf, size_t len, int64_t off);
ELSA_API int elsa_file_pwrite_full(int fd, const void *buf, size_t len, int64_t off);

#ifdef __cplusplus
}
#endif
#endif
