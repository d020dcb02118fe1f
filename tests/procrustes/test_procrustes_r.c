/* Cross-check of lib/procrustes against R's `shapes` (Debian r-cran-shapes):
 * riemdist, procdist (all types, with and without reflection), procOPA and
 * procGPA (mean shape, rho, sizes, rmsrho, percent variance, sdev, GSS) on
 * synthetic 3D and 2D sets and on the first 6 hand-gestures meshes, to 1e-8
 * relative.  Skips with a message when Rscript or the package is missing,
 * and the hands case when the shared data are absent. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#define REL 1e-8

/* ---- the reference table written by procrustes_check.R ------------------- */

typedef struct ref_entry {
    char name[96];
    int n;
    double *v;
} ref_entry;

typedef struct ref_table {
    int n;
    ref_entry e[4096];
} ref_table;

static ref_table *ref_read(const char *path)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    ref_table *t = calloc(1, sizeof *t);
    assert_non_null(t);
    static char line[1 << 20];
    while (fgets(line, sizeof line, f)) {
        char *save = NULL, *tok = strtok_r(line, " \n", &save);
        if (!tok)
            continue;
        assert_true(t->n < 4096);
        ref_entry *e = &t->e[t->n++];
        snprintf(e->name, sizeof e->name, "%s", tok);
        int cap = 16;
        e->v = malloc((size_t)cap * sizeof *e->v);
        while ((tok = strtok_r(NULL, " \n", &save))) {
            if (e->n == cap)
                e->v = realloc(e->v, (size_t)(cap *= 2) * sizeof *e->v);
            e->v[e->n++] = strtod(tok, NULL);
        }
    }
    fclose(f);
    return t;
}

static void ref_free(ref_table *t)
{
    for (int i = 0; i < t->n; i++)
        free(t->e[i].v);
    free(t);
}

static const ref_entry *ref_get(const ref_table *t, const char *name)
{
    for (int i = 0; i < t->n; i++)
        if (!strcmp(t->e[i].name, name))
            return &t->e[i];
    print_message("missing reference value %s\n", name);
    fail();
    return NULL;
}

/* The worst relative deviation seen per category, for the report. */
static struct {
    const char *what;
    double worst;
    int count;
} stats[16];
static int n_stats;

static void note(const char *what, double dev)
{
    int i = 0;
    while (i < n_stats && strcmp(stats[i].what, what))
        i++;
    if (i == n_stats) {
        stats[n_stats].what = what;
        stats[n_stats].worst = 0;
        stats[n_stats++].count = 0;
    }
    if (dev > stats[i].worst)
        stats[i].worst = dev;
    stats[i].count++;
}

static void report(const char *label)
{
    print_message("%s: worst relative deviation from R shapes\n", label);
    for (int i = 0; i < n_stats; i++)
        print_message("  %-14s %.3g  (%d comparisons)\n", stats[i].what, stats[i].worst,
                      stats[i].count);
    n_stats = 0;
}

/* Compares count values with reference name: relative to the largest
 * reference magnitude (vectors) or to the value itself (scalars);
 * floor: entries below it (in magnitude) are skipped (tiny PCA percents). */
static void compare(const ref_table *t, const char *what, const char *name, const double *mine,
                    int count, double floor)
{
    const ref_entry *e = ref_get(t, name);
    if (e->n != count) {
        print_message("%s: R has %d values, elsa %d\n", name, e->n, count);
        fail();
    }
    double scale = 0;
    for (int i = 0; i < count; i++)
        scale = fmax(scale, fabs(e->v[i]));
    double worst = 0;
    int at = -1;
    for (int i = 0; i < count; i++) {
        if (fabs(e->v[i]) < floor)
            continue;
        double dev = fabs(mine[i] - e->v[i]) / fmax(floor > 0 ? fabs(e->v[i]) : scale, 1e-300);
        if (scale == 0)
            dev = fabs(mine[i]);
        if (dev > worst) {
            worst = dev;
            at = i;
        }
    }
    note(what, worst);
    if (worst > REL) {
        print_message("%s[%d]: elsa %.17g, R %.17g (relative %.3g)\n", name, at, mine[at],
                      e->v[at], worst);
        fail();
    }
}

/* ---- running R ------------------------------------------------------------ */

static int have_r(void)
{
    if (system("command -v Rscript > /dev/null 2>&1") != 0) {
        print_message("skipped: Rscript not found (apt-get install r-base-core r-cran-shapes)\n");
        return 0;
    }
    if (system("Rscript -e 'suppressMessages(library(shapes))' > /dev/null 2>&1") != 0) {
        print_message("skipped: the R package shapes is missing (apt-get install r-cran-shapes)\n");
        return 0;
    }
    return 1;
}

static const char *script_path(char *buf, size_t size)
{
    const char *src = getenv("ELSA_SOURCE");
    snprintf(buf, size, "%s/tests/procrustes/procrustes_check.R", src && *src ? src : "..");
    return buf;
}

/* Writes the set (n x k x m) for R, runs the script, returns the table. */
static ref_table *run_r(const char *dir, int64_t n, int32_t k, int m, const double *X, int pairs,
                        const char *variants)
{
    char in[600], out[600], cmd[2400], script[600];
    snprintf(in, sizeof in, "%s/landmarks.txt", dir);
    snprintf(out, sizeof out, "%s/reference.txt", dir);
    FILE *f = fopen(in, "w");
    assert_non_null(f);
    fprintf(f, "%lld %d %d\n", (long long)n, (int)k, m);
    for (int64_t r = 0; r < n * k; r++) {
        for (int a = 0; a < m; a++)
            fprintf(f, "%.17g ", X[r * m + a]);
        fputc('\n', f);
    }
    fclose(f);
    snprintf(cmd, sizeof cmd, "Rscript '%s' '%s' '%s' %d %s 2> '%s/r.log'",
             script_path(script, sizeof script), in, out, pairs, variants, dir);
    double t0 = elsa_now();
    int rc = system(cmd);
    if (rc != 0) {
        snprintf(cmd, sizeof cmd, "cat '%s/r.log'", dir);
        (void)!system(cmd);
    }
    assert_int_equal(rc, 0);
    print_message("R reference computed in %.1f s\n", elsa_now() - t0);
    return ref_read(out);
}

/* ---- the comparisons -------------------------------------------------------- */

static void check_pairs(const ref_table *t, int64_t n, int32_t k, int m, const double *X,
                        int pairs)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_set *s = NULL;
    assert_int_equal(elsa_procrustes_set_alloc(ctx, n, k, m, &s), 0);
    for (int64_t i = 0; i < n; i++)
        assert_int_equal(elsa_procrustes_set_put(ctx, s, i, X + i * k * m), 0);
    static const struct {
        const char *r;
        elsa_procrustes_type type;
    } types[] = {{"riemdist", ELSA_PROCRUSTES_RIEMANNIAN},
                 {"full", ELSA_PROCRUSTES_FULL},
                 {"partial", ELSA_PROCRUSTES_PARTIAL},
                 {"riemannian", ELSA_PROCRUSTES_RIEMANNIAN},
                 {"sizeandshape", ELSA_PROCRUSTES_SIZE_AND_SHAPE}};
    double *D = malloc((size_t)(n * n) * sizeof *D);
    for (int rf = 0; rf <= 1; rf++)
        for (size_t ty = 0; ty < sizeof types / sizeof *types; ty++) {
            assert_int_equal(elsa_procrustes_distance_matrix(ctx, s, types[ty].type, rf, D), 0);
            for (int i = 0; i < pairs; i++)
                for (int j = i + 1; j < pairs; j++) {
                    char name[96];
                    snprintf(name, sizeof name, "%s_%d_%d_%d", types[ty].r, i, j, rf);
                    double d;
                    assert_int_equal(elsa_procrustes_distance(ctx, types[ty].type, rf, k, m,
                                                              X + i * k * m, X + j * k * m, &d),
                                     0);
                    compare(t, "distance", name, &d, 1, 0);
                    compare(t, "distance matrix", name, &D[i * n + j], 1, 0);
                    /* the RMS type is size-and-shape / sqrt(k) */
                    if (types[ty].type == ELSA_PROCRUSTES_SIZE_AND_SHAPE) {
                        double r;
                        assert_int_equal(elsa_procrustes_distance(ctx, ELSA_PROCRUSTES_RMS, rf, k,
                                                                  m, X + i * k * m,
                                                                  X + j * k * m, &r),
                                         0);
                        r *= sqrt((double)k);
                        compare(t, "rms", name, &r, 1, 0);
                    }
                }
        }
    free(D);
    for (int i = 0; i < pairs; i++)
        for (int j = i + 1; j < pairs; j++)
            for (int sc = 0; sc <= 1; sc++)
                for (int rf = 0; rf <= 1; rf++) {
                    elsa_procrustes_opa_result o;
                    assert_int_equal(elsa_procrustes_opa(ctx, k, m, X + i * k * m, X + j * k * m,
                                                         sc, rf, &o, NULL, NULL),
                                     0);
                    char name[96], tag[32];
                    snprintf(tag, sizeof tag, "%d_%d_%d_%d", i, j, sc, rf);
                    snprintf(name, sizeof name, "opa_R_%s", tag);
                    compare(t, "OPA R", name, o.R, m * m, 0);
                    snprintf(name, sizeof name, "opa_s_%s", tag);
                    compare(t, "OPA s", name, &o.s, 1, 0);
                    snprintf(name, sizeof name, "opa_OSS_%s", tag);
                    compare(t, "OPA OSS", name, &o.OSS, 1, 0);
                    snprintf(name, sizeof name, "opa_rmsd_%s", tag);
                    compare(t, "OPA rmsd", name, &o.rmsd, 1, 0);
                }
    /* Helmertized (R) and centred (elsa) coordinates give the same distances. */
    const ref_entry *h = ref_get(t, "helmert_gap");
    print_message("Helmertized vs centred riemdist in R: largest gap %.3g\n", h->v[0]);
    assert_true(h->v[0] < 1e-12);
    elsa_procrustes_set_free(&s);
    elsa_context_free(&ctx);
}

static void check_gpa(const ref_table *t, int64_t n, int32_t k, int m, const double *X,
                      const char *variants)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_set *s = NULL;
    assert_int_equal(elsa_procrustes_set_alloc(ctx, n, k, m, &s), 0);
    for (int64_t i = 0; i < n; i++)
        assert_int_equal(elsa_procrustes_set_put(ctx, s, i, X + i * k * m), 0);
    static const char *all[] = {"default", "noscale", "partial", "expomap", "reflect", "tol"};
    for (int v = 0; v < 6; v++) {
        if (!strstr(variants, all[v]))
            continue;
        elsa_procrustes_gpa_options o = elsa_procrustes_gpa_options_default();
        if (!strcmp(all[v], "noscale"))
            o.scale = 0;
        if (!strcmp(all[v], "partial"))
            o.tangent = ELSA_PROCRUSTES_TANGENT_PARTIAL;
        if (!strcmp(all[v], "expomap"))
            o.tangent = ELSA_PROCRUSTES_TANGENT_EXPOMAP;
        if (!strcmp(all[v], "reflect"))
            o.reflect = 1;
        if (!strcmp(all[v], "tol"))
            o.tol1 = o.tol2 = 1e-9;
        elsa_procrustes_gpa *g = NULL;
        double t0 = elsa_now();
        int rc = elsa_procrustes_gpa_run(ctx, s, &o, &g);
        if (rc)
            print_message("%s\n", elsa_context_message(ctx));
        assert_int_equal(rc, 0);
        print_message("GPA %-8s elsa %.4f s: %d sweeps, %d scaling rounds, rmsrho %.10g\n",
                      all[v], elsa_now() - t0, g->sweeps, g->rounds, g->rmsrho);
        char name[96];
#define CMP(what, field, data, count, floor)                               \
    snprintf(name, sizeof name, "gpa_%s_%s", all[v], field);              \
    compare(t, what, name, data, count, floor)
        CMP("GPA mean", "mshape", g->mean, k * m, 0);
        CMP("GPA rho", "rho", g->rho, (int)n, 0);
        CMP("GPA size", "size", g->size, (int)n, 0);
        CMP("GPA rmsrho", "rmsrho", &g->rmsrho, 1, 0);
        CMP("GPA rmsd1", "rmsd1", &g->rmsd1, 1, 0);
        CMP("GPA percent", "percent", g->percent, g->n_pc, 1e-6);
        double sd_floor = g->sdev[0] * 1e-4;
        CMP("GPA sdev", "pcasd", g->sdev, g->n_pc, sd_floor);
        CMP("GPA GSS", "GSS", &g->GSS, 1, 0);
#undef CMP
        elsa_procrustes_gpa_free(&g);
    }
    elsa_procrustes_set_free(&s);
    elsa_context_free(&ctx);
}

/* ---- data ------------------------------------------------------------------- */

/* n shapes of k landmarks: base + noise, then a random similarity; shape 2
 * is mirrored (first coordinate negated) so that reflections matter. */
static double *synthetic(int64_t n, int32_t k, int m, uint64_t seed)
{
    uint64_t st = seed;
    double *base = malloc((size_t)(k * m) * sizeof *base);
    double *X = malloc((size_t)(n * k * m) * sizeof *X);
    for (int i = 0; i < k * m; i++)
        base[i] = 2 * elsa_splitmix64_uniform(&st) - 1;
    for (int64_t i = 0; i < n; i++) {
        double R[9], ang[3], sc = 0.5 + 2 * elsa_splitmix64_uniform(&st), t[3];
        for (int a = 0; a < 3; a++) {
            ang[a] = 6.283 * elsa_splitmix64_uniform(&st);
            t[a] = 10 * elsa_splitmix64_uniform(&st) - 5;
        }
        if (m == 2) {
            R[0] = cos(ang[0]);
            R[1] = -sin(ang[0]);
            R[2] = sin(ang[0]);
            R[3] = cos(ang[0]);
        } else { /* Rz Ry Rx */
            double cz = cos(ang[0]), sz = sin(ang[0]), cy = cos(ang[1]), sy = sin(ang[1]),
                   cx = cos(ang[2]), sx = sin(ang[2]);
            double A[9] = {cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
                           sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
                           -sy,     cy * sx,                cy * cx};
            memcpy(R, A, sizeof A);
        }
        for (int32_t p = 0; p < k; p++) {
            double y[3];
            for (int a = 0; a < m; a++)
                y[a] = base[p * m + a] + 0.25 * (2 * elsa_splitmix64_uniform(&st) - 1);
            if (i == 2)
                y[0] = -y[0];
            for (int a = 0; a < m; a++) {
                double v = 0;
                for (int b = 0; b < m; b++)
                    v += R[a * m + b] * y[b];
                X[(i * k + p) * m + a] = sc * v + t[a];
            }
        }
    }
    free(base);
    return X;
}

static void run_case(const char *label, int64_t n, int32_t k, int m, const double *X, int pairs,
                     const char *variants)
{
    char dir[512];
    tu_tmpdir(dir, sizeof dir);
    ref_table *t = run_r(dir, n, k, m, X, pairs, variants);
    check_pairs(t, n, k, m, X, pairs);
    check_gpa(t, n, k, m, X, variants);
    const ref_entry *tg = ref_get(t, "time_gpa_default");
    print_message("R procGPA (default) took %.2f s on %lld x %d\n", tg->v[0], (long long)n,
                  (int)k);
    report(label);
    ref_free(t);
    tu_rmdir_all(dir);
}

static void test_synthetic_3d(void **state)
{
    (void)state;
    if (!have_r())
        skip();
    double *X = synthetic(8, 12, 3, 2385);
    run_case("synthetic 3D, 8 x 12", 8, 12, 3, X, 4, "default,noscale,partial,expomap,reflect,tol");
    free(X);
}

static void test_synthetic_2d(void **state)
{
    (void)state;
    if (!have_r())
        skip();
    double *X = synthetic(7, 10, 2, 977);
    run_case("synthetic 2D, 7 x 10", 7, 10, 2, X, 4, "default,noscale,partial,expomap,reflect,tol");
    free(X);
}

/* More shapes than coordinates: R's bgpa takes its other branch. */
static void test_synthetic_many(void **state)
{
    (void)state;
    if (!have_r())
        skip();
    double *X = synthetic(20, 4, 2, 4242);
    run_case("synthetic 2D, 20 x 4", 20, 4, 2, X, 3, "default,noscale,reflect");
    free(X);
}

static void test_hands(void **state)
{
    (void)state;
    char dir[1024];
    TU_REQUIRE_DATA("hand-gestures/0.off", dir);
    if (!have_r())
        skip();
    const int n = 6; /* R's procGPA is slow on a hand: keep the test short */
    double *X = NULL;
    int32_t k = 0;
    elsa_context *ctx = elsa_context_alloc();
    for (int i = 0; i < n; i++) {
        char sub[64], path[1024];
        snprintf(sub, sizeof sub, "hand-gestures/%d.off", i);
        assert_non_null(tu_data_path(sub, path, sizeof path));
        elsa_mesh *mesh = NULL;
        elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
        elsa_mesh_file_read_info ri = {0};
        assert_int_equal(elsa_mesh_read(ctx, path, &ro, &mesh, &ri), 0);
        if (!X) {
            k = mesh->V;
            X = malloc((size_t)n * (size_t)k * 3 * sizeof *X);
        }
        assert_int_equal(mesh->V, k);
        memcpy(X + (size_t)i * k * 3, mesh->X, (size_t)k * 3 * sizeof *X);
        elsa_mesh_free(&mesh);
    }
    elsa_context_free(&ctx);
    run_case("hand-gestures 0-5, 1515 landmarks", n, k, 3, X, 2, "default");
    free(X);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_synthetic_3d),
        cmocka_unit_test(test_synthetic_2d),
        cmocka_unit_test(test_synthetic_many),
        cmocka_unit_test(test_hands),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
