/* elsa store: temporary files, locking, copying and committing (the
 * atomicity design is described in store.h). */
#define _GNU_SOURCE /* copy_file_range, renameat2, F_OFD_SETLK */
#include "store/store_internal.h"
#include "core/file.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* ---- temporary files, locking, copying -------------------------------------- */

/* A path that ends in '/' names a folder: no store. */
static int store_path_is_folder(const char *path)
{
    size_t n = strlen(path);
    return n == 0 || path[n - 1] == '/';
}

/* Whether the temporary file name (in folder dir, pid its writer's) is
 * stale: its process is gone, or nobody holds the lock its writer keeps on
 * it (an OFD lock, taken right after creating it) and it is older than a
 * minute (the pid was reused). */
static int temp_stale(const char *dir, const char *name, long pid, int64_t *bytes)
{
    char p[PATH_MAX + 256];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    struct stat st;
    if (lstat(p, &st) != 0 || !S_ISREG(st.st_mode))
        return 0;
    *bytes = (int64_t)st.st_size;
    if (kill((pid_t)pid, 0) != 0 && errno == ESRCH)
        return 1;
    if (time(NULL) - st.st_mtime < 60)
        return 0;
    int fd = open(p, O_RDWR | O_CLOEXEC);
    if (fd < 0)
        return 0;
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    int free_lock = fcntl(fd, F_OFD_GETLK, &fl) == 0 && fl.l_type == F_UNLCK;
    close(fd);
    return free_lock;
}

/* Lists, or with remove != 0 removes, the ".<base>.elsa-tmp.<pid>.*" files
 * of dead writers beside path; returns how many, their bytes in *bytes and
 * the first one's name in first (may be NULL). */
static int64_t stale_temporaries(const char *path, int remove, int64_t *bytes, char *first,
                                 size_t first_size)
{
    char dir[PATH_MAX], base[PATH_MAX], prefix[PATH_MAX + 16];
    int64_t found = 0;
    *bytes = 0;
    if (first && first_size)
        first[0] = '\0';
    if (store_path_is_folder(path))
        return 0;
    elsa_file_split(path, dir, sizeof dir, base, sizeof base);
    int n = snprintf(prefix, sizeof prefix, ".%s.elsa-tmp.", base);
    if (n <= 0 || (size_t)n >= sizeof prefix)
        return 0;
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, prefix, (size_t)n) != 0)
            continue;
        char *end;
        long pid = strtol(e->d_name + n, &end, 10);
        if (end == e->d_name + n || *end != '.' || pid <= 0 || pid == (long)getpid())
            continue;
        int64_t b = 0;
        if (!temp_stale(dir, e->d_name, pid, &b))
            continue;
        char p[PATH_MAX + 256];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (remove && unlink(p) != 0)
            continue;
        if (first && !first[0])
            snprintf(first, first_size, "%s", e->d_name);
        found++;
        *bytes += b;
    }
    closedir(d);
    return found;
}

int64_t elsa_store_stale_temporaries(const char *path, int64_t *bytes, char *first,
                                     size_t first_size)
{
    int64_t b = 0;
    int64_t n = stale_temporaries(path, 0, &b, first, first_size);
    if (bytes)
        *bytes = b;
    return n;
}

int64_t elsa_store_stale_removed(const elsa_store *s)
{
    return s->stale_removed;
}

/* A write lock on the whole of fd's file, held by this open file
 * description (an OFD lock: not taken by another process or another
 * descriptor, and independent of HDF5's own flock).  0, or -1 with errno
 * (EAGAIN or EACCES when another holds it). */
static int write_lock(int fd)
{
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    return fcntl(fd, F_OFD_SETLK, &fl);
}

/* Creates an empty temporary file beside path (mode 0666 & ~umask); its
 * name in *tmp (malloc'd). */
int store_temp_create(elsa_context *ctx, elsa_store *s, const char *path, char **tmp)
{
    char dir[PATH_MAX], base[PATH_MAX];
    if (store_path_is_folder(path))
        return elsa_error(ctx, ELSA_EUSAGE, "'%s' names a folder, not a file", path);
    elsa_file_split(path, dir, sizeof dir, base, sizeof base);
    int64_t bytes = 0;
    s->stale_removed = stale_temporaries(path, 1, &bytes, NULL, 0);
    size_t size = strlen(dir) + strlen(base) + 64;
    char *name = elsa_malloc(ctx, size, 1);
    if (!name)
        return ELSA_ENOMEM;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    unsigned long r = (unsigned long)ts.tv_nsec ^ ((unsigned long)ts.tv_sec << 20);
    for (int attempt = 0; attempt < 100; attempt++) {
        snprintf(name, size, "%s/.%s.elsa-tmp.%ld.%lx", dir, base, (long)getpid(),
                 r + (unsigned long)attempt);
        int fd = open(name, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            /* held until the handle is destroyed: a live writer's file is
             * never taken for a stale one, even when its pid is reused */
            if (write_lock(fd) != 0) {
                int err = errno;
                close(fd);
                unlink(name);
                elsa_free(name);
                return elsa_error(ctx, ELSA_EIO, "%s: cannot lock a temporary file in '%s': %s",
                                  path, dir, strerror(err));
            }
            s->tmp_fd = fd;
            *tmp = name;
            return ELSA_OK;
        }
        if (errno != EEXIST) {
            int err = errno;
            elsa_free(name);
            return elsa_error(ctx, ELSA_EIO, "%s: cannot create a temporary file in '%s': %s",
                              path, dir, strerror(err));
        }
    }
    elsa_free(name);
    return elsa_error(ctx, ELSA_EIO, "%s: cannot find a free temporary name in '%s'", path, dir);
}

int store_fsync_path(const char *path, int directory)
{
    int fd = open(path, (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
    if (fd < 0)
        return -1;
    int rc = fsync(fd);
    if (rc != 0 && directory && (errno == EINVAL || errno == EBADF))
        rc = 0; /* some file systems cannot fsync a folder */
    close(fd);
    return rc;
}

/* Locks the committed file at path against other updaters (OFD lock, which
 * does not interfere with HDF5's flock of readers) and returns its
 * descriptor in *fd. */
int store_lock_original(elsa_context *ctx, const char *path, int *out_fd)
{
    for (int attempt = 0; attempt < 10; attempt++) {
        int fd = open(path, O_RDWR | O_CLOEXEC);
        if (fd < 0 && (errno == EACCES || errno == EROFS))
            fd = open(path, O_RDONLY | O_CLOEXEC);
        if (fd < 0)
            return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
        int flags = fcntl(fd, F_GETFL);
        if ((flags & O_ACCMODE) == O_RDWR) {
            if (write_lock(fd) != 0) {
                int err = errno;
                close(fd);
                if (err == EAGAIN || err == EACCES)
                    return elsa_error(ctx, ELSA_EIO,
                                      "%s: another elsa process is updating this store; try "
                                      "again when it has finished",
                                      path);
                return elsa_error(ctx, ELSA_EIO, "%s: cannot lock: %s", path, strerror(err));
            }
        }
        /* The path may have been replaced by a commit between open and lock. */
        struct stat a, b;
        if (fstat(fd, &a) == 0 && stat(path, &b) == 0 && a.st_ino == b.st_ino &&
            a.st_dev == b.st_dev) {
            *out_fd = fd;
            return ELSA_OK;
        }
        close(fd);
    }
    return elsa_error(ctx, ELSA_EIO, "%s: the file keeps changing while being opened", path);
}

/* Copies the file open at src to the (empty) file tmp, keeping src's mode. */
int store_copy_to(elsa_context *ctx, const char *path, int src, const char *tmp)
{
    struct stat st;
    if (fstat(src, &st) != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot stat: %s", path, strerror(errno));
    int dst = open(tmp, O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (dst < 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", tmp, strerror(errno));
    int rc = ELSA_OK;
    off_t in = 0, total = st.st_size;
    int use_range = 1;
    char *buf = NULL;
    while (in < total) {
        ssize_t n = -1;
        if (use_range) {
            off_t out = in;
            n = copy_file_range(src, &in, dst, &out, (size_t)(total - in), 0);
            if (n < 0 && (errno == EXDEV || errno == ENOSYS || errno == EINVAL ||
                          errno == EOPNOTSUPP)) {
                use_range = 0;
                continue;
            }
        } else {
            if (!buf && !(buf = malloc((size_t)1 << 20))) {
                rc = elsa_error(ctx, ELSA_ENOMEM, "out of memory");
                break;
            }
            n = pread(src, buf, (size_t)1 << 20, in);
            if (n > 0) {
                ssize_t w = 0;
                while (w < n) {
                    ssize_t k = pwrite(dst, buf + w, (size_t)(n - w), in + w);
                    if (k <= 0) {
                        n = -1;
                        break;
                    }
                    w += k;
                }
                if (n > 0)
                    in += n;
            }
        }
        if (n < 0) {
            rc = elsa_error(ctx, ELSA_EIO, "%s: cannot copy to '%s': %s", path, tmp,
                            strerror(errno));
            break;
        }
        if (n == 0) {
            rc = elsa_error(ctx, ELSA_EIO, "%s: changed size while being copied", path);
            break;
        }
    }
    free(buf);
    if (rc == ELSA_OK && fchmod(dst, st.st_mode & 07777) != 0)
        rc = elsa_error(ctx, ELSA_EIO, "%s: cannot set mode: %s", tmp, strerror(errno));
    if (close(dst) != 0 && rc == ELSA_OK)
        rc = elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", tmp, strerror(errno));
    return rc;
}

/* ---- committing -------------------------------------------------------------- */

static int write_session_provenance(elsa_context *ctx, elsa_store *s)
{
    hid_t g = store_provenance_group(ctx, s);
    if (g < 0)
        return elsa_context_status(ctx);
    char when[64];
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    int rc = store_attr_string(ctx, s, g, s->prov_path, "time", when);
    if (!rc)
        rc = store_attr_string(ctx, s, g, s->prov_path, "elsa_version", elsa_version());
    if (!rc)
        rc = store_attr_string(ctx, s, g, s->prov_path, "operation",
                               s->creating ? "create" : "update");
    if (!rc)
        rc = store_attr_int64(ctx, s, g, s->prov_path, "rows_before", s->creating ? 0 : s->N0);
    if (!rc)
        rc = store_attr_int64(ctx, s, g, s->prov_path, "rows_after", s->N);
    H5Gclose(g);
    return rc;
}

static int store_commit(elsa_context *ctx, elsa_store *s)
{
    if (!s->writable)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: opened read-only; nothing to commit", s->path);
    if (s->broken)
        return elsa_error(ctx, ELSA_EIO, "%s: an earlier write failed; not committing",
                          s->path);
    if (s->creating && s->N == 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: a new store needs at least one row", s->path);
    int rc = store_labels_extend(ctx, s);
    if (!rc)
        rc = write_session_provenance(ctx, s);
    if (rc)
        return rc;
    store_close_handles(s);
    hid_t f = s->file;
    s->file = -1;
    if (H5Fclose(f) < 0)
        return store_h5_error(ctx, s, ELSA_EIO, NULL, "cannot write '%s'", s->tmp_path);
    if (store_fsync_path(s->tmp_path, 0) != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot flush '%s' to disk: %s", s->path,
                          s->tmp_path, strerror(errno));
    int r;
    if (s->creating && !s->opts.overwrite) {
        r = renameat2(AT_FDCWD, s->tmp_path, AT_FDCWD, s->path, RENAME_NOREPLACE);
        if (r != 0 && errno == EEXIST)
            return elsa_error(ctx, ELSA_EUSAGE, "%s appeared while the store was written; "
                                                "not replacing it",
                              s->path);
        if (r != 0 && (errno == EINVAL || errno == ENOSYS))
            r = rename(s->tmp_path, s->path);
    } else
        r = rename(s->tmp_path, s->path);
    if (r != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot rename '%s' to it: %s", s->path,
                          s->tmp_path, strerror(errno));
    elsa_free(s->tmp_path);
    s->tmp_path = NULL; /* published: nothing to remove */
    char dir[PATH_MAX];
    elsa_file_split(s->path, dir, sizeof dir, NULL, 0);
    if (store_fsync_path(dir, 1) != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: renamed, but cannot flush folder '%s': %s",
                          s->path, dir, strerror(errno));
    return ELSA_OK;
}

int elsa_store_commit(elsa_context *ctx, elsa_store **s)
{
    if (!s || !*s)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_store_commit: no store");
    store_quiet q = store_quiet_begin();
    int rc = store_commit(ctx, *s);
    store_destroy(*s, 1);
    *s = NULL;
    store_quiet_end(q);
    return rc;
}
