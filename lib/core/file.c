/* elsa core: temporary files with ordinary permissions. */
#include "core/file.h"

#include <stdlib.h>
#include <sys/stat.h>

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
