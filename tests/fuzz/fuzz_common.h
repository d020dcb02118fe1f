/* Shared by the libFuzzer harnesses: each input is written to a file (the
 * readers under test take paths), read, and the file removed. */
#ifndef ELSA_FUZZ_COMMON_H
#define ELSA_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Writes size bytes to a fresh file in $TMPDIR (or /tmp) ending in ext;
 * its name in path (PATH_MAX-sized).  0, or -1 when it cannot. */
static inline int fuzz_file(const uint8_t *data, size_t size, const char *ext, char *path,
                            size_t path_size)
{
    const char *dir = getenv("TMPDIR");
    snprintf(path, path_size, "%s/elsa-fuzz-%ld-XXXXXX%s", dir && *dir ? dir : "/tmp",
             (long)getpid(), ext);
    int fd = mkstemps(path, (int)strlen(ext));
    if (fd < 0)
        return -1;
    size_t done = 0;
    while (done < size) {
        ssize_t w = write(fd, data + done, size - done);
        if (w <= 0) {
            close(fd);
            unlink(path);
            return -1;
        }
        done += (size_t)w;
    }
    close(fd);
    return 0;
}

#endif
