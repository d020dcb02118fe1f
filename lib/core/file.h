/* elsa core: temporary files for atomic output (write, then rename). */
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

#ifdef __cplusplus
}
#endif
#endif
