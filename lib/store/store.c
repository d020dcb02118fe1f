/* elsa store: creating, opening, validating, committing; reading rows.
 * The atomicity design is described in store.h. */
#define _GNU_SOURCE /* copy_file_range, renameat2, F_OFD_SETLK */
#include "store/store_internal.h"
#include "core/file.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "mesh/geometry.h"

/* ---- small helpers shared by the module ---------------------------------- */

typedef struct h5_walk {
    char desc[256];
    int found;
} h5_walk;

static herr_t h5_walk_cb(unsigned n, const H5E_error2_t *err, void *data)
{
    h5_walk *w = data;
    if (!w->found && err->desc && *err->desc) {
        /* a failed system call comes as "file write failed: time = ...\n,
         * filename = ..., errno = 28, error message = '...', ...": keep its
         * head and the system's message, on one line */
        const char *d = err->desc, *em = strstr(d, "error message = '");
        const char *end = em ? strchr(em + 17, '\'') : NULL;
        const char *head = em ? strpbrk(d, ":,") : NULL; /* "file write failed:", "... properly," */
        if (em && end && head && head < em)
            snprintf(w->desc, sizeof w->desc, "%.*s: %.*s", (int)(head - d), d,
                     (int)(end - em - 17), em + 17);
        else
            snprintf(w->desc, sizeof w->desc, "%s", d);
        for (char *c = w->desc; *c; c++)
            if (*c == '\n' || *c == '\r')
                *c = ' ';
        w->found = 1;
    }
    (void)n;
    return 0;
}

int store_h5_error(elsa_context *ctx, const elsa_store *s, int status, const char *object,
                   const char *fmt, ...)
{
    char what[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    h5_walk w = {{0}, 0};
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk_cb, &w);
    H5Eclear2(H5E_DEFAULT);
    const char *file = s && s->path ? s->path : "store";
    if (w.found)
        return elsa_error(ctx, status, "%s: %s%s%s (HDF5: %s)", file, object ? object : "",
                          object ? ": " : "", what, w.desc);
    return elsa_error(ctx, status, "%s: %s%s%s", file, object ? object : "", object ? ": " : "",
                      what);
}

hid_t store_string_type(size_t size)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0)
        return t;
    H5Tset_size(t, size);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
}

hid_t store_dcpl(const elsa_store *s, int rank, const hsize_t *chunk, int level, hid_t type,
                 const void *fill)
{
    hid_t p = H5Pcreate(H5P_DATASET_CREATE);
    if (p < 0)
        return p;
    if (level < 0)
        level = s->opts.deflate;
    /* shuffle only helps deflate; the checksum is always on */
    if (H5Pset_chunk(p, rank, chunk) < 0 || (level > 0 && H5Pset_shuffle(p) < 0) ||
        (level > 0 && H5Pset_deflate(p, (unsigned)level) < 0) || H5Pset_fletcher32(p) < 0 ||
        (fill && H5Pset_fill_value(p, type, fill) < 0) ||
        H5Pset_fill_time(p, H5D_FILL_TIME_IFSET) < 0) {
        H5Pclose(p);
        return -1;
    }
    return p;
}

hid_t store_dapl(size_t chunk_bytes)
{
    hid_t p = H5Pcreate(H5P_DATASET_ACCESS);
    if (p < 0)
        return p;
    size_t bytes = 4 * chunk_bytes;
    if (bytes < ((size_t)1 << 20))
        bytes = (size_t)1 << 20;
    H5Pset_chunk_cache(p, 521, bytes, 1.0);
    return p;
}

static int attr_write(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, hid_t type, const void *value)
{
    if (H5Aexists(obj, key) > 0 && H5Adelete(obj, key) < 0)
        return store_h5_error(ctx, s, ELSA_EIO, objname, "cannot replace attribute '%s'", key);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = sp < 0 ? -1 : H5Acreate2(obj, key, type, sp, H5P_DEFAULT, H5P_DEFAULT);
    int rc = ELSA_OK;
    if (a < 0 || H5Awrite(a, type, value) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, objname, "cannot write attribute '%s'", key);
    if (a >= 0)
        H5Aclose(a);
    if (sp >= 0)
        H5Sclose(sp);
    return rc;
}

int store_attr_string(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, const char *value)
{
    size_t n = strlen(value);
    if (n > 60000)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: %s: attribute '%s' is %zu bytes, more than 60000",
                          s->path, objname, key, n);
    hid_t t = store_string_type(n + 1);
    if (t < 0)
        return store_h5_error(ctx, s, ELSA_EIO, objname, "cannot make a string type");
    int rc = attr_write(ctx, s, obj, objname, key, t, value);
    H5Tclose(t);
    return rc;
}

int store_attr_int64(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                     const char *key, int64_t value)
{
    return attr_write(ctx, s, obj, objname, key, H5T_NATIVE_INT64, &value);
}

int store_attr_double(elsa_context *ctx, const elsa_store *s, hid_t obj, const char *objname,
                      const char *key, double value)
{
    return attr_write(ctx, s, obj, objname, key, H5T_NATIVE_DOUBLE, &value);
}

int store_check_component(elsa_context *ctx, const char *what, const char *name)
{
    if (!name || !*name)
        return elsa_error(ctx, ELSA_EUSAGE, "%s is empty", what);
    if (strchr(name, '/') || !strcmp(name, ".") || !strcmp(name, ".."))
        return elsa_error(ctx, ELSA_EUSAGE, "%s '%s' contains '/' or is '.' or '..'", what, name);
    if (strlen(name) >= ELSA_STORE_STRING_MAX)
        return elsa_error(ctx, ELSA_EUSAGE, "%s '%.40s...' is longer than %d bytes", what, name,
                          ELSA_STORE_STRING_MAX - 1);
    return ELSA_OK;
}

int store_write_string(elsa_context *ctx, const elsa_store *s, hid_t d, const char *dname,
                       size_t width, int64_t row, const char *value)
{
    char buf[ELSA_STORE_SOURCE_MAX];
    if (width > sizeof buf)
        return elsa_error(ctx, ELSA_EUSAGE, "string width %zu too large", width);
    memset(buf, 0, width);
    size_t n = strlen(value);
    if (n >= width)
        n = width - 1; /* callers check names; sources are cut */
    memcpy(buf, value, n);
    hid_t t = store_string_type(width);
    hid_t fs = H5Dget_space(d);
    hsize_t start = (hsize_t)row, count = 1;
    hid_t ms = H5Screate_simple(1, &count, NULL);
    int rc = ELSA_OK;
    if (t < 0 || fs < 0 || ms < 0 ||
        H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
        H5Dwrite(d, t, ms, fs, H5P_DEFAULT, buf) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, dname, "cannot write row %lld", (long long)row);
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    if (t >= 0)
        H5Tclose(t);
    return rc;
}

int store_read_string(elsa_context *ctx, const elsa_store *s, hid_t d, const char *dname,
                      size_t width, int64_t row, char *buf, size_t size)
{
    char tmp[ELSA_STORE_SOURCE_MAX];
    if (width > sizeof tmp)
        return elsa_error(ctx, ELSA_EUSAGE, "string width %zu too large", width);
    hid_t t = store_string_type(width);
    hid_t fs = H5Dget_space(d);
    hsize_t start = (hsize_t)row, count = 1;
    hid_t ms = H5Screate_simple(1, &count, NULL);
    int rc = ELSA_OK;
    if (t < 0 || fs < 0 || ms < 0 ||
        H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
        H5Dread(d, t, ms, fs, H5P_DEFAULT, tmp) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, dname,
                            "cannot read row %lld (corrupted store?)", (long long)row);
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    if (t >= 0)
        H5Tclose(t);
    if (rc == ELSA_OK) {
        tmp[width - 1] = '\0';
        if (size > 0)
            snprintf(buf, size, "%s", tmp);
    }
    return rc;
}

/* ---- options, probe -------------------------------------------------------- */

elsa_store_options elsa_store_options_default(void)
{
    /* No compression by default: float64 shape data deflates to only ~86%
     * of its size (measured on 600 ICT faces) at a cost larger than parsing
     * the meshes; --deflate N turns it on. */
    elsa_store_options o = {0, 1, 0};
    return o;
}

int elsa_store_probe(const char *path)
{
    static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return 0;
    struct stat st;
    int found = 0;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
        for (off_t off = 0; off + 8 <= st.st_size && !found; off = off ? 2 * off : 512) {
            unsigned char b[8];
            if (pread(fd, b, 8, off) != 8)
                break;
            found = memcmp(b, sig, 8) == 0;
        }
    }
    close(fd);
    return found;
}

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

/* Creates an empty temporary file beside path (mode 0666 & ~umask); its
 * name in *tmp (malloc'd). */
static int temp_create(elsa_context *ctx, elsa_store *s, const char *path, char **tmp)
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
            struct flock fl;
            memset(&fl, 0, sizeof fl);
            fl.l_type = F_WRLCK;
            fl.l_whence = SEEK_SET;
            if (fcntl(fd, F_OFD_SETLK, &fl) != 0) {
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

static int fsync_path(const char *path, int directory)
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
static int lock_original(elsa_context *ctx, const char *path, int *out_fd)
{
    for (int attempt = 0; attempt < 10; attempt++) {
        int fd = open(path, O_RDWR | O_CLOEXEC);
        if (fd < 0 && (errno == EACCES || errno == EROFS))
            fd = open(path, O_RDONLY | O_CLOEXEC);
        if (fd < 0)
            return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
        int flags = fcntl(fd, F_GETFL);
        if ((flags & O_ACCMODE) == O_RDWR) {
            struct flock fl;
            memset(&fl, 0, sizeof fl);
            fl.l_type = F_WRLCK;
            fl.l_whence = SEEK_SET;
            if (fcntl(fd, F_OFD_SETLK, &fl) != 0) {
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
static int copy_to(elsa_context *ctx, const char *path, int src, const char *tmp)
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

/* ---- handle life cycle ----------------------------------------------------- */

static elsa_store *store_new(elsa_context *ctx, const char *path)
{
    elsa_store *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return NULL;
    s->file = s->d_names = s->d_inputs = s->d_lengths = s->d_bending = s->d_positions = -1;
    s->lock_fd = s->tmp_fd = -1;
    s->opts = elsa_store_options_default();
    s->cache = elsa_malloc(ctx, 1, sizeof *s->cache);
    s->path = elsa_malloc(ctx, strlen(path) + 1, 1);
    if (!s->cache || !s->path) {
        elsa_free(s->cache);
        elsa_free(s->path);
        elsa_free(s);
        return NULL;
    }
    memcpy(s->path, path, strlen(path) + 1);
    return s;
}

static void close_handles(elsa_store *s)
{
    hid_t *ds[] = {&s->d_names, &s->d_inputs, &s->d_lengths, &s->d_bending, &s->d_positions};
    for (size_t i = 0; i < sizeof ds / sizeof *ds; i++)
        if (*ds[i] >= 0) {
            H5Dclose(*ds[i]);
            *ds[i] = -1;
        }
}

static void store_destroy(elsa_store *s, int remove_tmp)
{
    close_handles(s);
    if (s->file >= 0)
        H5Fclose(s->file);
    s->file = -1;
    H5Eclear2(H5E_DEFAULT);
    if (s->tmp_path && remove_tmp)
        unlink(s->tmp_path);
    if (s->lock_fd >= 0)
        close(s->lock_fd);
    if (s->tmp_fd >= 0)
        close(s->tmp_fd);
    if (s->cache) {
        store_names_clear(&s->cache->names);
        elsa_free(s->cache->faces.key);
        elsa_free(s->cache->faces.used);
        elsa_free(s->cache);
    }
    elsa_topology_free(&s->topo);
    elsa_manifold_free(&s->source);
    elsa_free(s->work);
    elsa_free(s->tmp_path);
    elsa_free(s->path);
    elsa_free(s);
}

void elsa_store_close(elsa_store **s)
{
    if (!s || !*s)
        return;
    store_quiet q = store_quiet_begin();
    store_destroy(*s, 1);
    store_quiet_end(q);
    *s = NULL;
}

static hid_t file_access(void)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0)
        H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
    return fapl;
}

/* ---- creating -------------------------------------------------------------- */

static hid_t make_group(elsa_context *ctx, const elsa_store *s, const char *name)
{
    hid_t g = H5Gcreate2(s->file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
        store_h5_error(ctx, s, ELSA_EIO, name, "cannot create group");
    return g;
}

/* An int32 dataset [rows, cols], or [rows] when cols is 0. */
int store_write_ints(elsa_context *ctx, const elsa_store *s, const char *name,
                     const int32_t *data, hsize_t rows, hsize_t cols, const char *desc)
{
    const int rank = cols ? 2 : 1;
    const hsize_t width = cols ? cols : 1;
    hsize_t dims[2] = {rows, cols};
    hsize_t chunk[2] = {rows, cols};
    if (chunk[0] * width * 4 > 65536)
        chunk[0] = 65536 / (width * 4);
    if (chunk[0] < 1)
        chunk[0] = 1;
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t p = store_dcpl(s, rank, chunk, s->opts.deflate > 0 ? s->opts.deflate : 1,
                         H5T_STD_I32LE, NULL);
    hid_t d = sp < 0 || p < 0 ? -1
                              : H5Dcreate2(s->file, name, H5T_STD_I32LE, sp, H5P_DEFAULT, p,
                                           H5P_DEFAULT);
    int rc = ELSA_OK;
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, name, "cannot write");
    if (rc == ELSA_OK)
        rc = store_attr_string(ctx, s, d, name, "description", desc);
    if (d >= 0)
        H5Dclose(d);
    if (p >= 0)
        H5Pclose(p);
    if (sp >= 0)
        H5Sclose(sp);
    return rc;
}

/* An extendible dataset with rows of shape inner (rank - 1 dims), 0 rows. */
static hid_t make_rows_dataset(elsa_context *ctx, const elsa_store *s, const char *name, int rank,
                               const hsize_t *inner, hid_t type, hsize_t chunk_rows,
                               const void *fill, int level, const char *desc)
{
    hsize_t dims[3] = {0, 0, 0}, maxdims[3] = {H5S_UNLIMITED, 0, 0}, chunk[3] = {chunk_rows, 0, 0};
    size_t row_bytes = H5Tget_size(type);
    for (int i = 1; i < rank; i++) {
        dims[i] = maxdims[i] = chunk[i] = inner[i - 1];
        row_bytes *= (size_t)inner[i - 1];
    }
    hid_t sp = H5Screate_simple(rank, dims, maxdims);
    hid_t p = store_dcpl(s, rank, chunk, level, type, fill);
    hid_t a = store_dapl(row_bytes * (size_t)chunk_rows);
    hid_t d = sp < 0 || p < 0 || a < 0 ? -1
                                       : H5Dcreate2(s->file, name, type, sp, H5P_DEFAULT, p, a);
    if (d < 0)
        store_h5_error(ctx, s, ELSA_EIO, name, "cannot create dataset");
    else if (store_attr_string(ctx, s, d, name, "description", desc)) {
        H5Dclose(d);
        d = -1;
    }
    if (a >= 0)
        H5Pclose(a);
    if (p >= 0)
        H5Pclose(p);
    if (sp >= 0)
        H5Sclose(sp);
    return d;
}

static int create_layout(elsa_context *ctx, elsa_store *s)
{
    const elsa_topology *t = s->topo;
    hid_t root = H5Gopen2(s->file, "/", H5P_DEFAULT);
    if (root < 0)
        return store_h5_error(ctx, s, ELSA_EIO, "/", "cannot open");
    int rc = store_attr_string(ctx, s, root, "/", "format", ELSA_STORE_FORMAT);
    if (!rc)
        rc = store_attr_int64(ctx, s, root, "/", "format_version", ELSA_STORE_FORMAT_VERSION);
    if (!rc)
        rc = store_attr_string(ctx, s, root, "/", "elsa_version", elsa_version());
    H5Gclose(root);
    const char *groups[] = {"/topology", "/shapes", "/shapes/labels", "/provenance", "/results"};
    for (size_t i = 0; i < sizeof groups / sizeof *groups && !rc; i++) {
        hid_t g = make_group(ctx, s, groups[i]);
        if (g < 0)
            rc = elsa_context_status(ctx);
        else
            H5Gclose(g);
    }
    if (!rc)
        rc = store_write_ints(ctx, s, "/topology/faces", t->faces, (hsize_t)t->F, 3,
                              "F x 3 vertex ids of each triangle, counter-clockwise from outside");
    if (!rc)
        rc = store_write_ints(ctx, s, "/topology/edges", t->edges, (hsize_t)t->E, 2,
                              "E x 2: edge k = (a, b), a < b, sorted by (a, b); the column "
                              "order of /shapes/lengths and /shapes/bending");
    if (rc)
        return rc;
    double nan = NAN;
    hsize_t cr = (hsize_t)s->opts.chunk_rows;
    hsize_t e = (hsize_t)t->E, v3[2] = {(hsize_t)t->V, 3};
    s->d_lengths = make_rows_dataset(ctx, s, "/shapes/lengths", 2, &e, H5T_IEEE_F64LE, cr, &nan,
                                     -1, "N x E edge lengths, row-major, edge order of "
                                         "/topology/edges");
    if (s->d_lengths < 0)
        return elsa_context_status(ctx);
    s->d_bending = make_rows_dataset(ctx, s, "/shapes/bending", 2, &e, H5T_IEEE_F64LE, cr, &nan,
                                     -1, "N x E bending angles in (-pi, pi] (DESIGN.md 1), NaN on "
                                         "boundary edges");
    if (s->d_bending < 0)
        return elsa_context_status(ctx);
    s->d_positions = make_rows_dataset(ctx, s, "/shapes/positions", 3, v3, H5T_IEEE_F64LE, cr,
                                       &nan, -1, "N x V x 3 vertex positions as imported");
    if (s->d_positions < 0)
        return elsa_context_status(ctx);
    hid_t st = store_string_type(ELSA_STORE_STRING_MAX);
    hid_t sr = store_string_type(ELSA_STORE_SOURCE_MAX);
    s->d_names = make_rows_dataset(ctx, s, "/shapes/names", 1, NULL, st, 64, NULL,
                                   s->opts.deflate > 0 ? s->opts.deflate : 1,
                                   "N unique row names");
    if (s->d_names >= 0)
        s->d_inputs = make_rows_dataset(ctx, s, "/provenance/inputs", 1, NULL, sr, 16, NULL,
                                        s->opts.deflate > 0 ? s->opts.deflate : 1,
                                        "N: the source (file) of every row");
    H5Tclose(st);
    H5Tclose(sr);
    if (s->d_names < 0 || s->d_inputs < 0)
        return elsa_context_status(ctx);
    return ELSA_OK;
}

static int check_options(elsa_context *ctx, const elsa_store_options *o)
{
    if (o->deflate < 0 || o->deflate > 9)
        return elsa_error(ctx, ELSA_EUSAGE, "deflate level %d is not in 0..9", o->deflate);
    if (o->chunk_rows < 1 || o->chunk_rows > 4096)
        return elsa_error(ctx, ELSA_EUSAGE, "chunk_rows %d is not in 1..4096", o->chunk_rows);
    return ELSA_OK;
}

static int store_create(elsa_context *ctx, const char *path, const elsa_topology *t,
                        const elsa_store_options *opts, elsa_store **out)
{
    elsa_store_options o = opts ? *opts : elsa_store_options_default();
    int rc = check_options(ctx, &o);
    if (rc)
        return rc;
    if (!t || t->E < 1 || t->F < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: a store needs a topology with faces", path);
    struct stat st;
    if (!o.overwrite && stat(path, &st) == 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s exists; not replacing it", path);
    elsa_store *s = store_new(ctx, path);
    if (!s)
        return ELSA_ENOMEM;
    s->opts = o;
    s->writable = s->creating = 1;
    s->version = ELSA_STORE_FORMAT_VERSION;
    snprintf(s->prov_path, sizeof s->prov_path, "/provenance");
    s->prov_made = 1;
    rc = elsa_topology_alloc(ctx, t->V, t->F, t->faces, &s->topo);
    if (!rc) {
        s->V = t->V;
        s->work = elsa_malloc(ctx, 2 * (size_t)t->E, sizeof(double));
        if (!s->work)
            rc = ELSA_ENOMEM;
    }
    if (!rc)
        rc = temp_create(ctx, s, path, &s->tmp_path);
    if (rc) {
        store_destroy(s, 1);
        return rc;
    }
    hid_t fapl = file_access();
    s->file = H5Fcreate(s->tmp_path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (s->file < 0)
        rc = store_h5_error(ctx, s, ELSA_EIO, NULL, "cannot create the HDF5 file '%s'",
                            s->tmp_path);
    if (fapl >= 0)
        H5Pclose(fapl);
    if (!rc)
        rc = create_layout(ctx, s);
    if (rc) {
        store_destroy(s, 1);
        return rc;
    }
    *out = s;
    return ELSA_OK;
}

int elsa_store_create(elsa_context *ctx, const char *path, const elsa_topology *t,
                      const elsa_store_options *opts, elsa_store **out)
{
    store_quiet q = store_quiet_begin();
    int rc = store_create(ctx, path, t, opts, out);
    store_quiet_end(q);
    return rc;
}

/* ---- opening and validating -------------------------------------------------- */

/* Reads a string attribute of obj (fixed or variable length) into buf;
 * returns 1 when present and a string, 0 when absent, -1 when unreadable,
 * -2 when not a string. */
int store_read_string_attr(hid_t obj, const char *key, char *buf, size_t size)
{
    if (H5Aexists(obj, key) <= 0)
        return 0;
    hid_t a = H5Aopen(obj, key, H5P_DEFAULT);
    if (a < 0)
        return -1;
    hid_t ft = H5Aget_type(a);
    int rc = -1;
    if (ft >= 0 && H5Tget_class(ft) != H5T_STRING)
        rc = -2;
    else if (ft >= 0 && H5Tis_variable_str(ft) > 0) {
        hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, H5T_VARIABLE);
        char *v = NULL;
        if (H5Aread(a, mt, &v) >= 0 && v) {
            snprintf(buf, size, "%s", v);
            H5free_memory(v);
            rc = 1;
        }
        H5Tclose(mt);
    } else if (ft >= 0) {
        size_t n = H5Tget_size(ft);
        char *v = calloc(n + 1, 1);
        hid_t mt = store_string_type(n + 1);
        if (v && H5Aread(a, mt, v) >= 0) {
            snprintf(buf, size, "%s", v);
            rc = 1;
        }
        H5Tclose(mt);
        free(v);
    }
    if (ft >= 0)
        H5Tclose(ft);
    H5Aclose(a);
    return rc;
}

hid_t store_open_checked(elsa_context *ctx, const elsa_store *s, const char *name,
                          H5T_class_t cls, int rank, hsize_t *dims, size_t row_bytes)
{
    htri_t ex = H5Lexists(s->file, name, H5P_DEFAULT);
    if (ex <= 0) {
        store_h5_error(ctx, s, ELSA_EINPUT, name,
                       "missing: not a complete elsa store (truncated or damaged?)");
        return -1;
    }
    hid_t dapl = store_dapl(row_bytes);
    hid_t d = H5Dopen2(s->file, name, dapl);
    if (d < 0)
        store_h5_error(ctx, s, ELSA_EINPUT, name, "cannot open (corrupted store?)");
    if (dapl >= 0)
        H5Pclose(dapl);
    if (d < 0)
        return -1;
    hid_t t = H5Dget_type(d);
    hid_t sp = H5Dget_space(d);
    int ok = t >= 0 && sp >= 0;
    const char *why = "unreadable type or shape";
    if (ok && H5Tget_class(t) != cls) {
        ok = 0;
        why = cls == H5T_FLOAT ? "not floating point" : cls == H5T_INTEGER ? "not integer"
                                                                            : "not strings";
    }
    if (ok && cls == H5T_STRING && H5Tis_variable_str(t) != 0) {
        ok = 0;
        why = "variable-length strings (elsa stores fixed-length strings)";
    }
    if (ok && cls == H5T_STRING && H5Tget_size(t) > ELSA_STORE_SOURCE_MAX) {
        ok = 0;
        why = "strings too wide";
    }
    if (ok && H5Sget_simple_extent_ndims(sp) != rank) {
        ok = 0;
        why = "wrong rank";
    }
    if (ok)
        H5Sget_simple_extent_dims(sp, dims, NULL);
    if (t >= 0)
        H5Tclose(t);
    if (sp >= 0)
        H5Sclose(sp);
    if (!ok) {
        H5Dclose(d);
        store_h5_error(ctx, s, ELSA_EINPUT, name, "%s (expected rank %d)", why, rank);
        return -1;
    }
    return d;
}

static int read_topology(elsa_context *ctx, elsa_store *s, int32_t V)
{
    hsize_t fd[2], ed[2];
    hid_t df = store_open_checked(ctx, s, "/topology/faces", H5T_INTEGER, 2, fd, 12);
    if (df < 0)
        return elsa_context_status(ctx);
    hid_t de = store_open_checked(ctx, s, "/topology/edges", H5T_INTEGER, 2, ed, 8);
    if (de < 0) {
        H5Dclose(df);
        return elsa_context_status(ctx);
    }
    int rc = ELSA_OK;
    int32_t *faces = NULL, *edges = NULL;
    if (fd[1] != 3 || fd[0] < 1 || fd[0] > INT32_MAX / 3)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /topology/faces: shape [%llu,%llu] is not [F,3]",
                        s->path, (unsigned long long)fd[0], (unsigned long long)fd[1]);
    else if (ed[1] != 2 || ed[0] < 1 || ed[0] > INT32_MAX / 2)
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /topology/edges: shape [%llu,%llu] is not [E,2]",
                        s->path, (unsigned long long)ed[0], (unsigned long long)ed[1]);
    if (!rc && (hsize_t)V > 3 * fd[0])
        rc = elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/positions: %d vertices, more than the "
                        "%llu faces of /topology/faces can use (corrupted?)", s->path, V,
                        (unsigned long long)fd[0]);
    if (!rc)
        rc = store_check_written(ctx, s, df, "/topology/faces");
    if (!rc)
        rc = store_check_written(ctx, s, de, "/topology/edges");
    if (!rc) {
        faces = elsa_malloc(ctx, 3 * (size_t)fd[0], sizeof *faces);
        edges = elsa_malloc(ctx, 2 * (size_t)ed[0], sizeof *edges);
        if (!faces || !edges)
            rc = ELSA_ENOMEM;
    }
    if (!rc && H5Dread(df, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, faces) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, "/topology/faces", "cannot read (corrupted?)");
    if (!rc && H5Dread(de, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, "/topology/edges", "cannot read (corrupted?)");
    if (!rc) {
        rc = elsa_topology_alloc(ctx, V, (int32_t)fd[0], faces, &s->topo);
        if (rc)
            elsa_error_prefix(ctx, "%s: /topology/faces: not a valid topology: ", s->path);
    }
    if (!rc && (hsize_t)s->topo->E != ed[0])
        rc = elsa_error(ctx, ELSA_EINPUT,
                        "%s: /topology/edges: %llu edges, but the faces have %d (corrupted?)",
                        s->path, (unsigned long long)ed[0], s->topo->E);
    if (!rc && memcmp(edges, s->topo->edges, 2 * sizeof(int32_t) * ed[0]) != 0)
        rc = elsa_error(ctx, ELSA_EINPUT,
                        "%s: /topology/edges: differ from the edges of /topology/faces "
                        "(corrupted?)",
                        s->path);
    elsa_free(faces);
    elsa_free(edges);
    H5Dclose(df);
    H5Dclose(de);
    return rc;
}

/* A dataset claims dims (its extent); the chunks HDF5 allocated say how
 * much was written.  Refuses (ELSA_EINPUT, naming the dataset) a dataset
 * whose extent needs more chunks than the file could hold (each chunk at
 * least its 4-byte checksum) or than were written: a store is only ever
 * extended by writing its rows, so an extent beyond the written chunks is
 * a damaged or crafted file, and reading it would return fill values (or,
 * for 1e12 rows, spin and run out of memory). */
int store_check_written(elsa_context *ctx, const elsa_store *s, hid_t d, const char *name)
{
    hid_t sp = H5Dget_space(d), dcpl = H5Dget_create_plist(d);
    hsize_t dims[8], chunk[8];
    int rank = sp >= 0 ? H5Sget_simple_extent_dims(sp, dims, NULL) : -1;
    int ok = rank >= 0 && rank <= 8 && dcpl >= 0;
    int chunked = ok && H5Pget_layout(dcpl) == H5D_CHUNKED;
    if (chunked && H5Pget_chunk(dcpl, rank, chunk) != rank)
        ok = 0;
    if (sp >= 0)
        H5Sclose(sp);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (!ok)
        return store_h5_error(ctx, s, ELSA_EINPUT, name, "unreadable shape or layout "
                              "(corrupted store?)");
    double need = 1, elems = 1;
    for (int i = 0; i < rank; i++) {
        elems *= (double)dims[i];
        if (chunked)
            need *= chunk[i] ? ceil((double)dims[i] / (double)chunk[i]) : INFINITY;
    }
    if (elems == 0)
        return ELSA_OK;
    struct stat st;
    double room = stat(s->tmp_path ? s->tmp_path : s->path, &st) == 0 ? (double)st.st_size : 0;
    if (!chunked) { /* a contiguous dataset: its bytes must fit in the file */
        if (elems > room)
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s: claims %.0f values, more than the "
                              "file of %.0f bytes holds (corrupted store?)", s->path, name,
                              elems, room);
        return ELSA_OK;
    }
    if (4 * need > room)
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: claims %llu rows, more than the file of "
                          "%.0f bytes can hold (corrupted store?)", s->path, name,
                          (unsigned long long)dims[0], room);
    hsize_t written = 0;
    hid_t all = H5Dget_space(d); /* every element selected */
    herr_t counted = all < 0 ? -1 : H5Dget_num_chunks(d, all, &written);
    if (all >= 0)
        H5Sclose(all);
    if (counted < 0)
        return store_h5_error(ctx, s, ELSA_EINPUT, name, "cannot count its chunks "
                              "(corrupted store?)");
    if ((double)written < need)
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: claims %llu rows, but only %.0f of its "
                          "%.0f chunks were written (corrupted store?)", s->path, name,
                          (unsigned long long)dims[0], (double)written, need);
    return ELSA_OK;
}

/* A text that names, labels or keys may hold: valid UTF-8 (no overlong
 * forms, no surrogates, nothing above U+10FFFF).  With names != 0 also no
 * control characters (U+0000..U+001F, U+007F). */
int store_text_ok(const char *text, int names)
{
    const unsigned char *p = (const unsigned char *)text;
    while (*p) {
        unsigned c = *p;
        if (c < 0x80) {
            if (names && (c < 0x20 || c == 0x7f))
                return 0;
            p++;
            continue;
        }
        int n = c >= 0xf0 ? 3 : c >= 0xe0 ? 2 : c >= 0xc2 ? 1 : -1;
        if (n < 0 || c > 0xf4)
            return 0;
        unsigned cp = c & (0x3fu >> n);
        for (int i = 1; i <= n; i++) {
            if ((p[i] & 0xc0) != 0x80)
                return 0;
            cp = (cp << 6) | (p[i] & 0x3fu);
        }
        if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
            (cp >= 0xd800 && cp <= 0xdfff))
            return 0;
        p += n + 1;
    }
    return 1;
}

int elsa_store_text_valid(const char *text, int name)
{
    size_t n = strlen(text);
    return n < ELSA_STORE_STRING_MAX && (!name || n > 0) && store_text_ok(text, name);
}

/* Reads every row name once: each must be non-empty UTF-8 without control
 * characters, and unique (the name index is kept). */
static int validate_names(elsa_context *ctx, elsa_store *s)
{
    const int64_t block = 1024;
    char *buf = elsa_malloc(ctx, (size_t)block, ELSA_STORE_STRING_MAX);
    if (!buf)
        return ELSA_ENOMEM;
    store_names *nm = &s->cache->names;
    hid_t t = store_string_type(ELSA_STORE_STRING_MAX);
    hid_t fs = H5Dget_space(s->d_names);
    int rc = ELSA_OK;
    for (int64_t r0 = 0; r0 < s->N && !rc; r0 += block) {
        hsize_t start = (hsize_t)r0, count = (hsize_t)(s->N - r0 < block ? s->N - r0 : block);
        hid_t ms = H5Screate_simple(1, &count, NULL);
        if (ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
            H5Dread(s->d_names, t, ms, fs, H5P_DEFAULT, buf) < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, "/shapes/names",
                                "cannot read rows %lld..%lld (corrupted store?)", (long long)r0,
                                (long long)(r0 + (int64_t)count - 1));
        if (ms >= 0)
            H5Sclose(ms);
        for (hsize_t i = 0; i < count && !rc; i++) {
            char *name = buf + i * ELSA_STORE_STRING_MAX;
            int64_t row = r0 + (int64_t)i;
            name[ELSA_STORE_STRING_MAX - 1] = '\0';
            int64_t prev = store_names_find(nm, name);
            if (!name[0])
                rc = elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/names: row %lld has an empty "
                                "name (corrupted store?)", s->path, (long long)row);
            else if (!store_text_ok(name, 1))
                rc = elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/names: the name of row %lld is "
                                "not UTF-8 text without control characters (corrupted "
                                "store?)", s->path, (long long)row);
            else if (prev >= 0)
                rc = elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/names: rows %lld and %lld are "
                                "both named '%s' (corrupted store?)", s->path, (long long)prev,
                                (long long)row, name);
            else
                rc = store_names_add(ctx, nm, name, row);
        }
    }
    H5Sclose(fs);
    H5Tclose(t);
    elsa_free(buf);
    if (rc)
        store_names_clear(nm);
    else
        nm->loaded = 1;
    return rc;
}

/* Reads every value of the label dataset d (path) once: each must be
 * UTF-8. */
static int validate_label(elsa_context *ctx, const elsa_store *s, hid_t d, const char *path)
{
    const int64_t block = 1024;
    char *buf = elsa_malloc(ctx, (size_t)block, ELSA_STORE_STRING_MAX);
    if (!buf)
        return ELSA_ENOMEM;
    hid_t t = store_string_type(ELSA_STORE_STRING_MAX);
    hid_t fs = H5Dget_space(d);
    int rc = ELSA_OK;
    for (int64_t r0 = 0; r0 < s->N && !rc; r0 += block) {
        hsize_t start = (hsize_t)r0, count = (hsize_t)(s->N - r0 < block ? s->N - r0 : block);
        hid_t ms = H5Screate_simple(1, &count, NULL);
        if (ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
            H5Dread(d, t, ms, fs, H5P_DEFAULT, buf) < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, path,
                                "cannot read rows %lld..%lld (corrupted store?)", (long long)r0,
                                (long long)(r0 + (int64_t)count - 1));
        if (ms >= 0)
            H5Sclose(ms);
        for (hsize_t i = 0; i < count && !rc; i++) {
            char *v = buf + i * ELSA_STORE_STRING_MAX;
            v[ELSA_STORE_STRING_MAX - 1] = '\0';
            if (!store_text_ok(v, 0))
                rc = elsa_error(ctx, ELSA_EINPUT, "%s: %s: the label of row %lld is not UTF-8 "
                                "(corrupted store?)", s->path, path, (long long)(r0 + (int64_t)i));
        }
    }
    H5Sclose(fs);
    H5Tclose(t);
    elsa_free(buf);
    return rc;
}

static int validate(elsa_context *ctx, elsa_store *s)
{
    char text[256];
    hid_t root = H5Gopen2(s->file, "/", H5P_DEFAULT);
    if (root < 0)
        return store_h5_error(ctx, s, ELSA_EINPUT, NULL,
                              "cannot open the root group (corrupted store?)");
    int r = store_read_string_attr(root, "format", text, sizeof text);
    if (r <= 0) {
        H5Gclose(root);
        if (r == 0)
            return elsa_error(ctx, ELSA_EINPUT,
                              "%s: an HDF5 file, but not an elsa shape-space store (no 'format' "
                              "attribute on /); stores are made by 'elsa import'",
                              s->path);
        return store_h5_error(ctx, s, ELSA_EINPUT, "/", "unreadable 'format' attribute");
    }
    if (strcmp(text, ELSA_STORE_FORMAT) != 0) {
        H5Gclose(root);
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: an HDF5 file, but not an elsa shape-space store (format is "
                          "'%.100s', not '" ELSA_STORE_FORMAT "')",
                          s->path, text);
    }
    long long version = -1;
    if (H5Aexists(root, "format_version") > 0) {
        hid_t a = H5Aopen(root, "format_version", H5P_DEFAULT);
        hid_t t = a >= 0 ? H5Aget_type(a) : -1;
        if (t >= 0 && H5Tget_class(t) == H5T_INTEGER)
            if (H5Aread(a, H5T_NATIVE_LLONG, &version) < 0)
                version = -1;
        if (t >= 0)
            H5Tclose(t);
        if (a >= 0)
            H5Aclose(a);
    }
    H5Gclose(root);
    if (version < 0)
        return store_h5_error(ctx, s, ELSA_EINPUT, "/",
                              "missing or unreadable integer 'format_version' (corrupted?)");
    if (version > ELSA_STORE_FORMAT_VERSION)
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: store format version %lld is newer than this elsa %s reads "
                          "(version %d); upgrade elsa to read it",
                          s->path, version, elsa_version(), ELSA_STORE_FORMAT_VERSION);
    if (version < 1)
        return elsa_error(ctx, ELSA_EINPUT, "%s: store format version %lld is not valid",
                          s->path, version);
    s->version = (int)version;

    hsize_t dn[1], dl[2], db[2], dp[3], di[1];
    s->d_positions = store_open_checked(ctx, s, "/shapes/positions", H5T_FLOAT, 3, dp, 0);
    if (s->d_positions < 0)
        return elsa_context_status(ctx);
    if (dp[2] != 3 || dp[1] < 3 || dp[1] > INT32_MAX / 3)
        return elsa_error(ctx, ELSA_EINPUT, "%s: /shapes/positions: shape is not [N,V,3]",
                          s->path);
    s->V = (int32_t)dp[1];
    s->N = (int64_t)dp[0];
    int rc = read_topology(ctx, s, s->V);
    if (rc)
        return rc;
    size_t rowb = 8 * (size_t)s->topo->E;
    /* reopen positions with a cache sized for its rows */
    H5Dclose(s->d_positions);
    s->d_positions = store_open_checked(ctx, s, "/shapes/positions", H5T_FLOAT, 3, dp, 24 * dp[1]);
    s->d_lengths = store_open_checked(ctx, s, "/shapes/lengths", H5T_FLOAT, 2, dl, rowb);
    s->d_bending = s->d_lengths < 0 ? -1
                                    : store_open_checked(ctx, s, "/shapes/bending", H5T_FLOAT, 2, db,
                                                   rowb);
    s->d_names = s->d_bending < 0 ? -1
                                  : store_open_checked(ctx, s, "/shapes/names", H5T_STRING, 1, dn,
                                                 ELSA_STORE_STRING_MAX * 64);
    s->d_inputs = s->d_names < 0 ? -1
                                 : store_open_checked(ctx, s, "/provenance/inputs", H5T_STRING, 1, di,
                                                ELSA_STORE_SOURCE_MAX * 16);
    if (s->d_positions < 0 || s->d_inputs < 0)
        return elsa_context_status(ctx);
    const char *bad = NULL;
    if (dl[0] != dp[0] || dl[1] != (hsize_t)s->topo->E)
        bad = "/shapes/lengths";
    else if (db[0] != dp[0] || db[1] != (hsize_t)s->topo->E)
        bad = "/shapes/bending";
    else if (dn[0] != dp[0])
        bad = "/shapes/names";
    else if (di[0] != dp[0])
        bad = "/provenance/inputs";
    if (bad)
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: %s: shape disagrees with N = %lld, V = %d, E = %d of the store "
                          "(corrupted?)",
                          s->path, bad, (long long)s->N, s->V, s->topo->E);
    {
        hid_t ds[] = {s->d_names, s->d_inputs, s->d_lengths, s->d_bending, s->d_positions};
        const char *dn_[] = {"/shapes/names", "/provenance/inputs", "/shapes/lengths",
                             "/shapes/bending", "/shapes/positions"};
        for (int i = 0; i < 5; i++) {
            rc = store_check_written(ctx, s, ds[i], dn_[i]);
            if (rc)
                return rc;
        }
    }
    {
        const char *groups[] = {"/shapes/labels", "/results", "/provenance"};
        for (int i = 0; i < 3; i++) {
            int kind = elsa_store_path_kind(s, groups[i]);
            if (kind == 2)
                return elsa_error(ctx, ELSA_EINPUT, "%s: %s is a dataset, not a group "
                                  "(corrupted store?)", s->path, groups[i]);
        }
    }
    rc = validate_names(ctx, s);
    if (rc)
        return rc;
    /* every label has N rows */
    int64_t nk = 0;
    rc = elsa_store_child_count(ctx, s, "/shapes/labels", &nk);
    for (int64_t k = 0; k < nk && !rc; k++) {
        char key[ELSA_STORE_STRING_MAX], path[ELSA_STORE_STRING_MAX + 32];
        rc = elsa_store_child_name(ctx, s, "/shapes/labels", k, key, sizeof key);
        if (rc)
            break;
        snprintf(path, sizeof path, "/shapes/labels/%s", key);
        hsize_t dk[1];
        hid_t d = store_open_checked(ctx, s, path, H5T_STRING, 1, dk, 0);
        if (d < 0)
            return elsa_context_status(ctx);
        if (dk[0] != dp[0])
            rc = elsa_error(ctx, ELSA_EINPUT,
                            "%s: %s: %llu rows, the store has %lld (corrupted?)", s->path, path,
                            (unsigned long long)dk[0], (long long)s->N);
        if (!rc && !store_text_ok(key, 0))
            rc = elsa_error(ctx, ELSA_EINPUT, "%s: a label key is not UTF-8 (corrupted store?)",
                            s->path);
        if (!rc)
            rc = store_check_written(ctx, s, d, path);
        if (!rc)
            rc = validate_label(ctx, s, d, path);
        H5Dclose(d);
    }
    return rc;
}

static int store_open(elsa_context *ctx, const char *path, elsa_store_mode mode,
                      const elsa_store_options *opts, elsa_store **out)
{
    if (mode != ELSA_STORE_READ && mode != ELSA_STORE_UPDATE)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: unknown open mode %d", path, (int)mode);
    struct stat st;
    if (stat(path, &st) != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (S_ISDIR(st.st_mode))
        return elsa_error(ctx, ELSA_EINPUT, "%s: is a folder, not a store", path);
    if (access(path, R_OK) != 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (!elsa_store_probe(path))
        return elsa_error(ctx, ELSA_EINPUT,
                          "%s: not an HDF5 file (no HDF5 signature), so not an elsa store; "
                          "stores are made by 'elsa import'",
                          path);
    elsa_store_options o = opts ? *opts : elsa_store_options_default();
    int rc = check_options(ctx, &o);
    if (rc)
        return rc;
    elsa_store *s = store_new(ctx, path);
    if (!s)
        return ELSA_ENOMEM;
    s->opts = o;
    const char *h5path = path;
    if (mode == ELSA_STORE_UPDATE) {
        s->writable = 1;
        rc = lock_original(ctx, path, &s->lock_fd);
        if (!rc)
            rc = temp_create(ctx, s, path, &s->tmp_path);
        if (!rc)
            rc = copy_to(ctx, path, s->lock_fd, s->tmp_path);
        h5path = s->tmp_path;
    }
    if (!rc) {
        hid_t fapl = file_access();
        s->file = H5Fopen(h5path, s->writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl);
        if (s->file < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, NULL,
                                "an HDF5 signature, but HDF5 cannot open it: truncated or "
                                "corrupted file");
        if (fapl >= 0)
            H5Pclose(fapl);
    }
    if (!rc)
        rc = validate(ctx, s);
    if (!rc)
        rc = store_source_read(ctx, s);
    if (!rc && s->writable) {
        s->work = elsa_malloc(ctx, 2 * (size_t)s->topo->E, sizeof(double));
        if (!s->work)
            rc = ELSA_ENOMEM;
    }
    if (rc) {
        store_destroy(s, 1);
        return rc;
    }
    s->N0 = s->N;
    if (s->writable) {
        for (int k = 1; k < 100000; k++) {
            snprintf(s->prov_path, sizeof s->prov_path, "/provenance/update_%03d", k);
            if (elsa_store_path_kind(s, s->prov_path) == 0)
                break;
        }
    }
    *out = s;
    return ELSA_OK;
}

int elsa_store_open(elsa_context *ctx, const char *path, elsa_store_mode mode,
                    const elsa_store_options *opts, elsa_store **out)
{
    store_quiet q = store_quiet_begin();
    int rc = store_open(ctx, path, mode, opts, out);
    store_quiet_end(q);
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
    close_handles(s);
    hid_t f = s->file;
    s->file = -1;
    if (H5Fclose(f) < 0)
        return store_h5_error(ctx, s, ELSA_EIO, NULL, "cannot write '%s'", s->tmp_path);
    if (fsync_path(s->tmp_path, 0) != 0)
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
    if (fsync_path(dir, 1) != 0)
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

/* ---- sizes --------------------------------------------------------------------- */

int64_t elsa_store_N(const elsa_store *s) { return s->N; }
int32_t elsa_store_V(const elsa_store *s) { return s->V; }
int32_t elsa_store_E(const elsa_store *s) { return s->topo->E; }
int32_t elsa_store_F(const elsa_store *s) { return s->topo->F; }
const elsa_topology *elsa_store_topology(const elsa_store *s) { return s->topo; }
const char *elsa_store_path(const elsa_store *s) { return s->path; }
int elsa_store_format_version(const elsa_store *s) { return s->version; }

int64_t elsa_store_row_width(const elsa_store *s, elsa_store_matrix which)
{
    return which == ELSA_STORE_POSITIONS ? 3 * (int64_t)s->V : (int64_t)s->topo->E;
}

/* ---- reading rows and columns ------------------------------------------------------ */

hid_t store_matrix_dataset(const elsa_store *s, elsa_store_matrix which, const char **name)
{
    switch (which) {
    case ELSA_STORE_LENGTHS: *name = "/shapes/lengths"; return s->d_lengths;
    case ELSA_STORE_BENDING: *name = "/shapes/bending"; return s->d_bending;
    case ELSA_STORE_POSITIONS: *name = "/shapes/positions"; return s->d_positions;
    }
    *name = "?";
    return -1;
}

/* Reads the block [row0, row0+count) x [col0, col0+ncols) of a matrix viewed
 * as N x width. */
static int read_block(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                      int64_t row0, int64_t count, int64_t col0, int64_t ncols, double *out)
{
    const char *name;
    hid_t d = store_matrix_dataset(s, which, &name);
    if (d < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: unknown matrix %d", s->path, (int)which);
    hid_t fs = H5Dget_space(d);
    hsize_t start[3] = {(hsize_t)row0, 0, 0}, cnt[3] = {(hsize_t)count, 0, 0};
    int rank = which == ELSA_STORE_POSITIONS ? 3 : 2;
    if (rank == 2) {
        start[1] = (hsize_t)col0;
        cnt[1] = (hsize_t)ncols;
    } else if (ncols == 3 * (int64_t)s->V) {
        cnt[1] = (hsize_t)s->V;
        cnt[2] = 3;
    } else { /* a single coordinate column */
        start[1] = (hsize_t)(col0 / 3);
        start[2] = (hsize_t)(col0 % 3);
        cnt[1] = cnt[2] = 1;
    }
    /* The memory space has the selection's own shape: with a flat one HDF5 leaves its
     * contiguous fast path and a block of rows reads ten times slower (measured). */
    hid_t ms = H5Screate_simple(rank, cnt, NULL);
    int rc = ELSA_OK;
    if (fs < 0 || ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0 ||
        H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, out) < 0)
        rc = store_h5_error(ctx, s, ELSA_EINPUT, name,
                            "cannot read rows %lld..%lld (corrupted store?)", (long long)row0,
                            (long long)(row0 + count - 1));
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    return rc;
}

/* What every command relies on in the rows it reads: lengths in
 * [ELSA_LENGTH_MIN, ELSA_LENGTH_MAX]; bending angles finite in [-pi, pi]
 * on interior edges and NaN on boundary edges; positions finite within the
 * float range of mesh files.  out holds count rows of matrix which from
 * row0, or one column col of every row (col >= 0). */
static int check_values(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                        int64_t row0, int64_t count, int64_t col, const double *out)
{
    const elsa_topology *t = s->topo;
    const int64_t w = col >= 0 ? 1 : elsa_store_row_width(s, which);
    const double pi = 3.14159265358979323846 + 1e-12;
    int bad = 0; /* one pass without a branch per value, the culprit after */
    for (int64_t q = 0; q < count * w; q++) {
        double x = out[q];
        int64_t c = col >= 0 ? col : q % w;
        if (which == ELSA_STORE_LENGTHS)
            bad |= !elsa_length_ok(x);
        else if (which == ELSA_STORE_BENDING)
            bad |= t->edge_faces[2 * c] < 0 || t->edge_faces[2 * c + 1] < 0 ? !isnan(x)
                                                                             : !(fabs(x) <= pi);
        else
            bad |= !(fabs(x) <= FLT_MAX);
    }
    if (!bad)
        return ELSA_OK;
    const char *name;
    store_matrix_dataset(s, which, &name);
    for (int64_t q = 0; q < count * w; q++) {
        double x = out[q];
        int64_t c = col >= 0 ? col : q % w, row = col >= 0 ? row0 + q : row0 + q / w;
        if (which == ELSA_STORE_LENGTHS && !elsa_length_ok(x))
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld: edge %lld has length %g "
                              "(outside the lengths elsa takes, [%g, %g]; a damaged store?)",
                              s->path, name, (long long)row, (long long)c, x, ELSA_LENGTH_MIN,
                              ELSA_LENGTH_MAX);
        if (which == ELSA_STORE_BENDING) {
            int boundary = t->edge_faces[2 * c] < 0 || t->edge_faces[2 * c + 1] < 0;
            if (boundary && !isnan(x))
                return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld, edge %lld: a boundary "
                                  "edge has bending angle %g, not NaN (a damaged store?)",
                                  s->path, name, (long long)row, (long long)c, x);
            if (!boundary && !(fabs(x) <= pi))
                return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld, edge %lld: bending "
                                  "angle %g is not in [-pi, pi] (a damaged store?)", s->path,
                                  name, (long long)row, (long long)c, x);
        }
        if (which == ELSA_STORE_POSITIONS && !(fabs(x) <= FLT_MAX))
            return elsa_error(ctx, ELSA_EINPUT, "%s: %s: row %lld, vertex %lld: coordinate %g "
                              "is not finite within the float range (a damaged store?)",
                              s->path, name, (long long)row, (long long)(c / 3), x);
    }
    return ELSA_OK;
}

int elsa_store_rows(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                    int64_t row0, int64_t count, double *out)
{
    if (row0 < 0 || count < 0 || row0 + count > s->N)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: rows %lld..%lld are out of range (N = %lld)",
                          s->path, (long long)row0, (long long)(row0 + count - 1),
                          (long long)s->N);
    if (count == 0)
        return ELSA_OK;
    store_quiet q = store_quiet_begin();
    int rc = read_block(ctx, s, which, row0, count, 0, elsa_store_row_width(s, which), out);
    store_quiet_end(q);
    return rc ? rc : check_values(ctx, s, which, row0, count, -1, out);
}

int elsa_store_row(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which, int64_t row,
                   double *out)
{
    return elsa_store_rows(ctx, s, which, row, 1, out);
}

int elsa_store_column(elsa_context *ctx, const elsa_store *s, elsa_store_matrix which,
                      int64_t col, double *out)
{
    int64_t w = elsa_store_row_width(s, which);
    if (col < 0 || col >= w)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: column %lld is out of range (width %lld)",
                          s->path, (long long)col, (long long)w);
    if (s->N == 0)
        return ELSA_OK;
    store_quiet q = store_quiet_begin();
    int rc = read_block(ctx, s, which, 0, s->N, col, 1, out);
    store_quiet_end(q);
    return rc ? rc : check_values(ctx, s, which, 0, s->N, col, out);
}

/* One row's string of dataset d (names or sources), range-checked. */
static int row_string(elsa_context *ctx, const elsa_store *s, int64_t row, hid_t d,
                      const char *dname, size_t max, char *buf, size_t size)
{
    if (row < 0 || row >= s->N)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: row %lld is out of range (N = %lld)", s->path,
                          (long long)row, (long long)s->N);
    store_quiet q = store_quiet_begin();
    int rc = store_read_string(ctx, s, d, dname, max, row, buf, size);
    store_quiet_end(q);
    return rc;
}

int elsa_store_row_name(elsa_context *ctx, const elsa_store *s, int64_t row, char *buf,
                        size_t size)
{
    return row_string(ctx, s, row, s->d_names, "/shapes/names", ELSA_STORE_STRING_MAX, buf, size);
}

int elsa_store_row_source(elsa_context *ctx, const elsa_store *s, int64_t row, char *buf,
                          size_t size)
{
    return row_string(ctx, s, row, s->d_inputs, "/provenance/inputs", ELSA_STORE_SOURCE_MAX, buf,
                      size);
}

int elsa_store_row_mesh(elsa_context *ctx, const elsa_store *s, int64_t row, elsa_mesh **out)
{
    elsa_mesh *m = NULL;
    int rc = elsa_mesh_alloc(ctx, s->V, s->topo->F, &m);
    if (rc)
        return rc;
    memcpy(m->faces, s->topo->faces, 3 * sizeof(int32_t) * (size_t)s->topo->F);
    rc = elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, row, m->X);
    if (rc) {
        elsa_mesh_free(&m);
        return rc;
    }
    *out = m;
    return ELSA_OK;
}

/* ---- names ------------------------------------------------------------------- */

static uint64_t name_hash(const char *s)
{
    uint64_t h = 1469598103934665603ull;
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 1099511628211ull;
    return h;
}

void store_names_clear(store_names *nm)
{
    if (nm->key)
        for (int64_t i = 0; i < nm->cap; i++)
            elsa_free(nm->key[i]);
    elsa_free(nm->key);
    elsa_free(nm->row);
    memset(nm, 0, sizeof *nm);
}

int64_t store_names_find(const store_names *nm, const char *name)
{
    if (!nm->cap)
        return -1;
    uint64_t mask = (uint64_t)nm->cap - 1;
    for (uint64_t i = name_hash(name) & mask;; i = (i + 1) & mask) {
        if (!nm->key[i])
            return -1;
        if (!strcmp(nm->key[i], name))
            return nm->row[i];
    }
}

static void names_put(store_names *nm, char *key, int64_t row)
{
    uint64_t mask = (uint64_t)nm->cap - 1;
    uint64_t i = name_hash(key) & mask;
    while (nm->key[i])
        i = (i + 1) & mask;
    nm->key[i] = key;
    nm->row[i] = row;
}

int store_names_add(elsa_context *ctx, store_names *nm, const char *name, int64_t row)
{
    if (2 * (nm->n + 1) > nm->cap) {
        int64_t cap = nm->cap ? 2 * nm->cap : 64;
        char **key = elsa_malloc(ctx, (size_t)cap, sizeof *key);
        int64_t *rows = elsa_malloc(ctx, (size_t)cap, sizeof *rows);
        if (!key || !rows) {
            elsa_free(key);
            elsa_free(rows);
            return ELSA_ENOMEM;
        }
        store_names old = *nm;
        nm->key = key;
        nm->row = rows;
        nm->cap = cap;
        for (int64_t i = 0; i < old.cap; i++)
            if (old.key[i])
                names_put(nm, old.key[i], old.row[i]);
        elsa_free(old.key);
        elsa_free(old.row);
    }
    size_t n = strlen(name) + 1;
    char *copy = elsa_malloc(ctx, n, 1);
    if (!copy)
        return ELSA_ENOMEM;
    memcpy(copy, name, n);
    names_put(nm, copy, row);
    nm->n++;
    return ELSA_OK;
}

int store_names_load(elsa_context *ctx, const elsa_store *s)
{
    store_names *nm = &s->cache->names;
    if (nm->loaded)
        return ELSA_OK;
    const int64_t block = 1024;
    char *buf = elsa_malloc(ctx, (size_t)block, ELSA_STORE_STRING_MAX);
    if (!buf)
        return ELSA_ENOMEM;
    hid_t t = store_string_type(ELSA_STORE_STRING_MAX);
    hid_t fs = H5Dget_space(s->d_names);
    int rc = ELSA_OK;
    for (int64_t r0 = 0; r0 < s->N && !rc; r0 += block) {
        hsize_t start = (hsize_t)r0, count = (hsize_t)(s->N - r0 < block ? s->N - r0 : block);
        hid_t ms = H5Screate_simple(1, &count, NULL);
        if (ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
            H5Dread(s->d_names, t, ms, fs, H5P_DEFAULT, buf) < 0)
            rc = store_h5_error(ctx, s, ELSA_EINPUT, "/shapes/names",
                                "cannot read rows %lld..%lld (corrupted store?)", (long long)r0,
                                (long long)(r0 + (int64_t)count - 1));
        if (ms >= 0)
            H5Sclose(ms);
        for (hsize_t i = 0; i < count && !rc; i++) {
            char *name = buf + i * ELSA_STORE_STRING_MAX;
            name[ELSA_STORE_STRING_MAX - 1] = '\0';
            if (store_names_find(nm, name) < 0)
                rc = store_names_add(ctx, nm, name, r0 + (int64_t)i);
        }
    }
    H5Sclose(fs);
    H5Tclose(t);
    elsa_free(buf);
    if (rc)
        store_names_clear(nm);
    else
        nm->loaded = 1;
    return rc;
}

int elsa_store_row_index(elsa_context *ctx, const elsa_store *s, const char *name, int64_t *row)
{
    store_quiet q = store_quiet_begin();
    int rc = store_names_load(ctx, s);
    store_quiet_end(q);
    if (rc)
        return rc;
    int64_t r = store_names_find(&s->cache->names, name);
    if (r < 0)
        return elsa_error(ctx, ELSA_EINPUT, "%s: no row named '%s'", s->path, name);
    *row = r;
    return ELSA_OK;
}
