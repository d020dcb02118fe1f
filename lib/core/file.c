/* elsa core: temporary files with ordinary permissions; whole pread/pwrite. */
#include "core/file.h"

#include <errno.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

int elsa_file_temp(char *name)
{
    int fd = mkstemp(name);
    if (fd < 0)
        return -1;
    mode_t mask = umask(0); /* read the umask: it can only be read by setting it */
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    return fd;
}

int elsa_file_pread_full(int fd, void *buf, size_t len, int64_t off)
{
    char *p = buf;
    while (len) {
        ssize_t r = pread(fd, p, len, (off_t)off);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0) {
            if (r == 0)
                errno = 0;
            return -1;
        }
        p += r;
        len -= (size_t)r;
        off += r;
    }
    return 0;
}

int elsa_file_pwrite_full(int fd, const void *buf, size_t len, int64_t off)
{
    const char *p = buf;
    while (len) {
        ssize_t w = pwrite(fd, p, len, (off_t)off);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            if (w == 0)
                errno = ENOSPC;
            return -1;
        }
        p += w;
        len -= (size_t)w;
        off += w;
    }
    return 0;
}
