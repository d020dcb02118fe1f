/* elsa core: temporary files for atomic output (write, then rename), whole
 * positioned reads and writes, a path's folder and base name, and whether
 * two paths name one file. */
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

/* The folder part of path and its base name, trailing slashes ignored
 * ("out/" is out): "a/b.obj" gives "a" and "b.obj", "b.obj" gives "." and
 * "b.obj", "/b" gives "/" and "b".  dir or base may be NULL (not wanted);
 * each is truncated to its size (dsize, bsize) and always terminated. */
ELSA_API void elsa_file_split(const char *path, char *dir, size_t dsize, char *base, size_t bsize);

/* 1 when paths a and b name one file: the same device and inode when both
 * exist (so symbolic and hard links, ./ and ../ count), else, when neither
 * exists, the same base name in the same real folder ("a.csv" and
 * "./a.csv"); 0 otherwise, and when one exists and the other does not.
 * Trailing slashes are ignored ("out/" is out). */
ELSA_API int elsa_file_same(const char *a, const char *b);

/* pread / pwrite of all len bytes at offset off, retrying short transfers
 * and EINTR.  Returns 0, or -1 with errno set (0 for end of file). */
ELSA_API int elsa_file_pread_full(int fd, void *buf, size_t len, int64_t off);
ELSA_API int elsa_file_pwrite_full(int fd, const void *buf, size_t len, int64_t off);

#ifdef __cplusplus
}
#endif
#endif
