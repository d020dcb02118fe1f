/* elsa core: temporary files with ordinary permissions; whole pread/pwrite;
 * paths. */
#include "core/file.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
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

void elsa_file_split(const char *path, char *dir, size_t dsize, char *base, size_t bsize)
{
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/')
        n--;
    size_t k = n;
    while (k > 0 && path[k - 1] != '/')
        k--;
    if (base)
        snprintf(base, bsize, "%.*s", (int)(n - k), path + k);
    if (!dir)
        return;
    if (k == 0)
        snprintf(dir, dsize, ".");
    else if (k == 1)
        snprintf(dir, dsize, "/");
    else
        snprintf(dir, dsize, "%.*s", (int)(k - 1), path);
}

int elsa_file_same(const char *a, const char *b)
{
    struct stat sa, sb;
    int ea = stat(a, &sa) == 0, eb = stat(b, &sb) == 0;
    if (ea || eb)
        return ea && eb && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    char da[PATH_MAX], db[PATH_MAX], ba[NAME_MAX + 1], bb[NAME_MAX + 1];
    char ra[PATH_MAX], rb[PATH_MAX];
    elsa_file_split(a, da, sizeof da, ba, sizeof ba);
    elsa_file_split(b, db, sizeof db, bb, sizeof bb);
    return !strcmp(ba, bb) && realpath(da, ra) && realpath(db, rb) && !strcmp(ra, rb);
}
