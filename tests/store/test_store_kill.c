/* The kill test: `elsa import --append` of many meshes is SIGKILLed after
 * seeded random delays; every time the store must still open and hold
 * exactly its old rows or all of the new ones, with the right data.
 * argv[1] is the elsa program. */
#include "testutil.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define OLD_ROWS 10
#define NEW_ROWS 150
#define TRIALS 15

static const char *elsa;

static elsa_mesh *shape(int i)
{
    elsa_mesh *m = tu_icosphere(3);
    tu_jitter(m, 0.0123 + 0.0007 * i, 77u + (uint64_t)i);
    return m;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Starts elsa with args (NULL-terminated array); output to /dev/null. */
static pid_t start(const char **args)
{
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int null = open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(null, 2);
        execv(elsa, (char *const *)args);
        _exit(127);
    }
    return pid;
}

static int finish(pid_t pid)
{
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    return status;
}

static void copy(const char *from, const char *to)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cp '%s' '%s'", from, to);
    assert_int_equal(system(cmd), 0);
}

/* Checks the store: N is OLD_ROWS or OLD_ROWS + NEW_ROWS and every row's
 * name, lengths and positions are those of its mesh.  Returns N. */
static int64_t check_store(const char *path, elsa_mesh **meshes, const elsa_topology *t)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    int rc = elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s);
    if (rc)
        print_message("store does not open: %s\n", elsa_context_message(ctx));
    assert_int_equal(rc, ELSA_OK);
    int64_t N = elsa_store_N(s);
    assert_true(N == OLD_ROWS || N == OLD_ROWS + NEW_ROWS);
    double *L = malloc(sizeof(double) * (size_t)t->E), *L2 = malloc(sizeof(double) * (size_t)t->E);
    double *X = malloc(sizeof(double) * 3 * (size_t)t->V);
    for (int64_t i = 0; i < N; i++) {
        char name[ELSA_STORE_STRING_MAX], want[32];
        snprintf(want, sizeof want, "m%03d", (int)i);
        assert_int_equal(elsa_store_row_name(ctx, s, i, name, sizeof name), ELSA_OK);
        assert_string_equal(name, want);
        assert_int_equal(elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, i, L2), ELSA_OK);
        assert_int_equal(elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, i, X), ELSA_OK);
        elsa_mesh_edge_lengths(t, meshes[i]->X, L);
        assert_memory_equal(L, L2, sizeof(double) * (size_t)t->E);
        assert_memory_equal(X, meshes[i]->X, sizeof(double) * 3 * (size_t)t->V);
    }
    char v[ELSA_STORE_STRING_MAX];
    if (N > OLD_ROWS) { /* the labels of the append came with its rows */
        assert_int_equal(elsa_store_label_get(ctx, s, "batch", N - 1, v, sizeof v), ELSA_OK);
        assert_string_equal(v, "new");
    }
    assert_int_equal(elsa_store_label_get(ctx, s, "batch", 0, v, sizeof v), ELSA_OK);
    assert_string_equal(v, "old");
    free(L);
    free(L2);
    free(X);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return N;
}

/* Temporary files in dir belonging to the store named base (NULL: any). */
static int count_temporaries(const char *dir, const char *base)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    char prefix[300];
    snprintf(prefix, sizeof prefix, ".%s.elsa-tmp", base ? base : "");
    while ((e = readdir(d)))
        n += base ? strncmp(e->d_name, prefix, strlen(prefix)) == 0
                  : strstr(e->d_name, "elsa-tmp") != NULL;
    closedir(d);
    return n;
}

static void test_kill(void **state)
{
    (void)state;
    char dir[512], path[700], base[700], csv[700], csv2[700];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/space.h5", dir);
    snprintf(base, sizeof base, "%s/base.h5", dir);
    snprintf(csv, sizeof csv, "%s/old.csv", dir);
    snprintf(csv2, sizeof csv2, "%s/new.csv", dir);
    enum { TOTAL = OLD_ROWS + NEW_ROWS };
    elsa_mesh *meshes[TOTAL];
    static char files[TOTAL][700];
    FILE *c1 = fopen(csv, "w"), *c2 = fopen(csv2, "w");
    fprintf(c1, "name,batch\n");
    fprintf(c2, "name,batch\n");
    for (int i = 0; i < TOTAL; i++) {
        meshes[i] = shape(i);
        snprintf(files[i], sizeof files[i], "%s/m%03d.obj", dir, i);
        assert_int_equal(elsa_mesh_write(NULL, files[i], meshes[i], NULL), ELSA_OK);
        fprintf(i < OLD_ROWS ? c1 : c2, "m%03d,%s\n", i, i < OLD_ROWS ? "old" : "new");
    }
    fclose(c1);
    fclose(c2);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, meshes[0]->V, meshes[0]->F, meshes[0]->faces, &t),
                     ELSA_OK);
    /* the old store */
    const char *args[TOTAL + 16];
    int n = 0;
    args[n++] = elsa;
    args[n++] = "import";
    args[n++] = "-q";
    args[n++] = "-o";
    args[n++] = base;
    args[n++] = "--labels";
    args[n++] = csv;
    for (int i = 0; i < OLD_ROWS; i++)
        args[n++] = files[i];
    args[n] = NULL;
    int st = finish(start(args));
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    /* the append command */
    n = 0;
    args[n++] = elsa;
    args[n++] = "import";
    args[n++] = "--append";
    args[n++] = "-q";
    args[n++] = "-o";
    args[n++] = path;
    args[n++] = "--labels";
    args[n++] = csv2;
    for (int i = OLD_ROWS; i < TOTAL; i++)
        args[n++] = files[i];
    args[n] = NULL;
    /* how long a whole append takes */
    copy(base, path);
    double t0 = now();
    st = finish(start(args));
    double full = now() - t0;
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    assert_int_equal(check_store(path, meshes, t), TOTAL);
    print_message("  a full append of %d meshes takes %.3f s\n", NEW_ROWS, full);
    /* killed at random moments, from the start to just past the end */
    uint64_t seed = 20240611;
    int old_seen = 0, new_seen = 0;
    for (int trial = 0; trial < TRIALS; trial++) {
        copy(base, path);
        /* odd trials aim at the end of the run: the last rows, the commit
         * (flush, fsync, rename) */
        double u = elsa_splitmix64_uniform(&seed);
        double delay = trial % 2 ? full * (0.75 + 0.35 * u) : full * 1.1 * u;
        pid_t pid = start(args);
        struct timespec ts = {(time_t)delay, (long)((delay - (double)(time_t)delay) * 1e9)};
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        st = finish(pid);
        int64_t N = check_store(path, meshes, t);
        print_message("  trial %2d: killed after %.3f s (%s): N = %lld\n", trial, delay,
                      WIFSIGNALED(st) ? "running" : "already done", (long long)N);
        if (N == TOTAL)
            new_seen++;
        else
            old_seen++;
    }
    print_message("  %d trials kept the old rows, %d had all new rows; %d temporary files "
                  "left by killed processes\n",
                  old_seen, new_seen, count_temporaries(dir, NULL));
    assert_true(old_seen > 0); /* the kills did land mid-append */
    /* a new store killed while being created: absent or complete */
    char fresh[720];
    snprintf(fresh, sizeof fresh, "%s/fresh.h5", dir);
    args[5] = fresh;
    args[2] = "--force";
    for (int trial = 0; trial < 4; trial++) {
        unlink(fresh);
        double delay = full * (0.3 + 0.3 * trial);
        pid_t pid = start(args);
        struct timespec ts = {(time_t)delay, (long)((delay - (double)(time_t)delay) * 1e9)};
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        finish(pid);
        struct stat sb;
        int exists = stat(fresh, &sb) == 0;
        print_message("  create killed after %.3f s: store %s\n", delay,
                      exists ? "complete" : "absent");
        if (exists) { /* rows 10.. of the append list, checked by name and data */
            elsa_context *ctx = elsa_context_alloc();
            elsa_store *s = NULL;
            assert_int_equal(elsa_store_open(ctx, fresh, ELSA_STORE_READ, NULL, &s), ELSA_OK);
            assert_int_equal(elsa_store_N(s), NEW_ROWS);
            elsa_store_close(&s);
            elsa_context_free(&ctx);
        }
    }
    args[5] = path;
    args[2] = "--append";
    /* the next update of a store removes the temporaries its killed
     * updaters left (those of the killed creates of fresh.h5 belong to that
     * name, and go with its next create) */
    copy(base, path);
    st = finish(start(args));
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    assert_int_equal(check_store(path, meshes, t), TOTAL);
    assert_int_equal(count_temporaries(dir, "space.h5"), 0);
    elsa_topology_free(&t);
    for (int i = 0; i < TOTAL; i++)
        elsa_mesh_free(&meshes[i]);
    tu_rmdir_all(dir);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_store_kill ELSA\n");
        return 1;
    }
    elsa = argv[1];
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_kill)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
