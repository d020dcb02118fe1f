/* `elsa procrustes` run as the user runs it: the distance CSV, the GPA in
 * the store, and every error path with its exit code.  argv[1] is elsa. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *elsa;
static char dir[512];
static char out_text[1 << 17], err_text[1 << 16];

/* Runs `elsa procrustes` with the NULL-terminated arguments (tu_run). */
static int run(const char *first, ...)
{
    const char *args[64];
    int n = 0;
    args[n++] = elsa;
    args[n++] = "procrustes";
    va_list ap;
    va_start(ap, first);
    for (const char *a = first; a && n < 62; a = va_arg(ap, const char *))
        args[n++] = a;
    va_end(ap);
    args[n] = NULL;
    return tu_run(dir, args, out_text, sizeof out_text, err_text, sizeof err_text);
}

/* exit code want, and stderr one line holding text (when given) */
static void expect(int code, int want, const char *text)
{
    assert_int_equal(code, want);
    if (text) {
        assert_non_null(strstr(err_text, text));
        char *nl = strchr(err_text, '\n');
        assert_true(nl && (!nl[1] || !strncmp(nl + 1, "try 'elsa", 9)));
    }
}

static char *at(const char *name)
{
    static char bufs[8][700];
    static int k;
    char *p = bufs[k++ % 8];
    snprintf(p, 700, "%s/%s", dir, name);
    return p;
}

/* A store of n jittered, moved icospheres. */
static void make_store(const char *path, int n, uint64_t seed)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_icosphere(1);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t), 0);
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_create(ctx, path, t, NULL, &s), 0);
    for (int i = 0; i < n; i++) {
        elsa_mesh *c = tu_icosphere(1);
        tu_jitter(c, 0.08, seed + (uint64_t)i);
        for (int32_t v = 0; v < c->V; v++) {
            double *x = c->X + 3 * v, a = 0.3 * i, y0 = x[0], y1 = x[1];
            x[0] = (1 + 0.1 * i) * (cos(a) * y0 - sin(a) * y1) + i;
            x[1] = (1 + 0.1 * i) * (sin(a) * y0 + cos(a) * y1);
            x[2] = (1 + 0.1 * i) * x[2] - 2.0 * i;
        }
        char name[32];
        snprintf(name, sizeof name, "s%d", i);
        assert_int_equal(elsa_store_append(ctx, s, name, c->X, NULL), 0);
        elsa_mesh_free(&c);
    }
    assert_int_equal(elsa_store_commit(ctx, &s), 0);
    elsa_topology_free(&t);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

static void test_success(void **state)
{
    (void)state;
    make_store(at("set.h5"), 6, 40);
    expect(run(at("set.h5"), "-o", at("d.csv"), "-q", NULL), 0, NULL);
    /* the CSV: header of names, symmetric, zero diagonal, equal to the library */
    FILE *f = fopen(at("d.csv"), "r");
    assert_non_null(f);
    char line[4096];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "name,s0,s1,s2,s3,s4,s5\n");
    double D[6][6];
    for (int i = 0; i < 6; i++) {
        assert_non_null(fgets(line, sizeof line, f));
        char *p = strchr(line, ',');
        assert_non_null(p);
        for (int j = 0; j < 6; j++) {
            D[i][j] = strtod(p + 1, &p);
            assert_true(*p == ',' || *p == '\n');
        }
    }
    assert_null(fgets(line, sizeof line, f));
    fclose(f);
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_open(ctx, at("set.h5"), ELSA_STORE_READ, NULL, &s), 0);
    int32_t V = elsa_store_V(s);
    double *X = malloc((size_t)6 * V * 3 * sizeof *X);
    assert_int_equal(elsa_store_rows(ctx, s, ELSA_STORE_POSITIONS, 0, 6, X), 0);
    for (int i = 0; i < 6; i++) {
        assert_true(D[i][i] == 0);
        for (int j = 0; j < 6; j++) {
            double d;
            assert_true(D[i][j] == D[j][i]);
            assert_int_equal(elsa_procrustes_distance(ctx, ELSA_PROCRUSTES_FULL, 0, V, 3,
                                                      X + i * V * 3, X + j * V * 3, &d),
                             0);
            assert_double_equal(D[i][j], d, 1e-13);
        }
    }
    /* the GPA in the store */
    int rank;
    int64_t dims[4];
    assert_int_equal(elsa_store_result_dims(ctx, s, "gpa", "mean", &rank, dims), 0);
    assert_int_equal(rank, 2);
    assert_int_equal(dims[0], V);
    assert_int_equal(dims[1], 3);
    double rho[6], rmsrho;
    assert_int_equal(elsa_store_result_read(ctx, s, "gpa", "rho", rho, 6), 0);
    assert_int_equal(elsa_store_attr_get_double(ctx, s, "/results/gpa", "rmsrho", &rmsrho), 0);
    double r2 = 0;
    for (int i = 0; i < 6; i++)
        r2 += rho[i] * rho[i];
    assert_double_equal(rmsrho, sqrt(r2 / 6), 1e-14);
    assert_int_equal(elsa_store_result_dims(ctx, s, "gpa", "loadings", &rank, dims), 0);
    assert_int_equal(dims[0], 5);
    elsa_store_close(&s);
    free(X);
    /* --json, other types, reflections, no scaling, another result name */
    expect(run(at("set.h5"), "--json", "-t", "size-and-shape", "--reflect", "--no-scale",
               "--tangent", "partial", "--result", "gpa2", "-o", at("d2.csv"), NULL),
           0, NULL);
    assert_non_null(strstr(out_text, "\"rmsrho\": "));
    assert_non_null(strstr(out_text, "\"result\": \"/results/gpa2\""));
    assert_non_null(strstr(out_text, "\"type\": \"size-and-shape\""));
    expect(run(at("set.h5"), "--no-gpa", "-t", "rms", "-o", "-", NULL), 0, NULL);
    assert_true(!strncmp(out_text, "name,s0,", 8));
    expect(run(at("set.h5"), "--no-store", NULL), 0, NULL);
    assert_non_null(strstr(out_text, "percent variance"));
    expect(run("--help", NULL), 0, NULL);
    assert_non_null(strstr(out_text, "usage: elsa procrustes"));
    elsa_context_free(&ctx);
}

static void test_errors(void **state)
{
    (void)state;
    make_store(at("one.h5"), 1, 7);
    make_store(at("ok.h5"), 4, 9);
    /* usage: 1 */
    expect(run(NULL), 1, "no store given");
    expect(run(at("ok.h5"), at("one.h5"), NULL), 1, "one store at a time");
    expect(run(at("ok.h5"), "--bogus", NULL), 1, "unknown option '--bogus'");
    expect(run(at("ok.h5"), "-t", "euclid", NULL), 1, "unknown --type 'euclid'");
    expect(run(at("ok.h5"), "--tangent", "x", NULL), 1, "unknown --tangent");
    expect(run(at("ok.h5"), "--tol", "-1", NULL), 1, "--tol wants");
    expect(run(at("ok.h5"), "--tol", "abc", NULL), 1, "--tol wants");
    expect(run(at("ok.h5"), "--modes", "-2", NULL), 1, "--modes wants");
    expect(run(at("ok.h5"), "--max-sweeps", "0", NULL), 1, "--max-sweeps wants");
    expect(run(at("ok.h5"), "--result", "a/b", NULL), 1, "--result wants");
    expect(run(at("ok.h5"), "--no-gpa", NULL), 1, "nothing to do");
    expect(run(at("ok.h5"), "--json", "-o", "-", NULL), 1, "both want stdout");
    /* bad input: 2 */
    expect(run(at("one.h5"), NULL), 2, "at least 2 shapes");
    expect(run(at("one.h5"), "--no-gpa", "-o", at("one.csv"), NULL), 0, NULL);
    tu_write_file(at("text.h5"), "not a store\n");
    expect(run(at("text.h5"), NULL), 2, "text.h5");
    /* I/O: 4 */
    expect(run(at("missing.h5"), NULL), 4, "missing.h5");
    expect(run(at("ok.h5"), "--no-store", "-o", at("no/such/dir/d.csv"), NULL), 4, "cannot write");
    /* numerical: 3, the result written unless --strict */
    expect(run(at("ok.h5"), "--tol", "0", "--max-sweeps", "1", "--result", "loose", NULL), 3,
           "did not converge");
    expect(run(at("ok.h5"), "--tol", "0", "--max-sweeps", "1", "--result", "strict", "--strict",
               NULL),
           3, "did not converge");
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_open(ctx, at("ok.h5"), ELSA_STORE_READ, NULL, &s), 0);
    assert_int_equal(elsa_store_path_kind(s, "/results/loose"), 1);
    assert_int_equal(elsa_store_path_kind(s, "/results/strict"), 0);
    double conv = 1;
    assert_int_equal(elsa_store_attr_get_double(ctx, s, "/results/loose", "converged", &conv), 0);
    assert_true(conv == 0);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s ELSA\n", argv[0]);
        return 2;
    }
    elsa = argv[1];
    tu_tmpdir(dir, sizeof dir);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_success),
        cmocka_unit_test(test_errors),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    tu_rmdir_all(dir);
    return rc;
}
