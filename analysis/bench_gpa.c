/* bench_gpa: GPA at mesh scale.
 *
 *  1. 600 shapes x 11,248 landmarks composed from ../shared/data/ict-face
 *     (neutral + random mixes of the 30 identity modes, each moved by a
 *     random similarity; a synthetic stand-in when the data are absent):
 *     elsa's time and peak memory.  R's procGPA cannot run at this size (it
 *     builds k x k centring matrices: out of 24 GiB at 30 faces, DESIGN 8).
 *  2. R procGPA against elsa on the sizes R handles: the 31 hand-gestures
 *     (1,515 landmarks) and 100 mixes of them, same data, same run: times,
 *     their ratio, and the largest differences of rmsrho, rho, percent and
 *     the mean shape.  Skipped without Rscript + shapes.
 *
 *   build/analysis/bench_gpa [N_FACES]      (ELSA_DATA, ELSA_SOURCE from meson)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "usage.h"
#include "elsa.h"

static uint64_t rng = 0x2385;
static double uniform(void)
{
    return elsa_splitmix64_uniform(&rng);
}
static double gauss(void)
{
    double u = uniform() + 1e-300, v = uniform();
    return sqrt(-2 * log(u)) * cos(6.283185307179586 * v);
}

/* X <- s X R + t with a random rotation R, s in [0.8, 1.25], |t| ~ 1. */
static void random_similarity(int32_t k, double *X)
{
    double q[4], n = 0;
    for (int i = 0; i < 4; i++) {
        q[i] = gauss();
        n += q[i] * q[i];
    }
    n = sqrt(n);
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                   2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                   2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
    double s = 0.8 + 0.45 * uniform(), t[3] = {gauss(), gauss(), gauss()};
    for (int32_t p = 0; p < k; p++) {
        double *v = X + 3 * p, u[3];
        for (int b = 0; b < 3; b++)
            u[b] = s * (v[0] * R[b] + v[1] * R[3 + b] + v[2] * R[6 + b]) + t[b];
        memcpy(v, u, sizeof u);
    }
}

static double peak_mib(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0;
}

/* Base shapes: ict-face neutral + 30 identities (or synthetic). */
static double *face_bases(int *n_base, int32_t *k, int *real)
{
    const char *root = getenv("ELSA_DATA");
    char path[2048];
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = 1;
    double *B = NULL;
    *real = 0;
    for (int i = 0; root && i <= 30; i++) {
        if (i == 0)
            snprintf(path, sizeof path, "%s/ict-face/neutral.obj", root);
        else
            snprintf(path, sizeof path, "%s/ict-face/identity%03d.obj", root, i - 1);
        elsa_mesh *m = NULL;
        elsa_mesh_file_read_info ri = {0};
        if (elsa_mesh_read(ctx, path, &ro, &m, &ri)) {
            if (i > 0)
                fprintf(stderr, "bench_gpa: %s\n", elsa_context_message(ctx));
            free(B);
            B = NULL;
            break;
        }
        if (i == 0) {
            *k = m->V;
            B = malloc((size_t)31 * (size_t)*k * 3 * sizeof *B);
        }
        memcpy(B + (size_t)i * *k * 3, m->X, (size_t)*k * 3 * sizeof *B);
        elsa_mesh_free(&m);
    }
    elsa_context_free(&ctx);
    if (B) {
        *real = 1;
        *n_base = 31;
        return B;
    }
    /* synthetic: a bumpy sphere and 30 smooth random modes */
    *k = 11248;
    *n_base = 31;
    B = malloc((size_t)31 * (size_t)*k * 3 * sizeof *B);
    for (int32_t p = 0; p < *k; p++) {
        double th = acos(1 - 2 * (p + 0.5) / *k), ph = 2.399963 * p;
        double r = 1 + 0.1 * sin(3 * th) * cos(2 * ph);
        B[3 * p] = r * sin(th) * cos(ph);
        B[3 * p + 1] = r * sin(th) * sin(ph);
        B[3 * p + 2] = r * cos(th);
    }
    for (int i = 1; i < 31; i++) {
        double a = gauss(), b = gauss(), c = gauss();
        for (int32_t p = 0; p < 3 * *k; p++)
            B[(size_t)i * *k * 3 + p] =
                B[p] * (1 + 0.05 * sin(a * B[p - p % 3] + b * B[p - p % 3 + 1] + c * i));
    }
    return B;
}

/* Shape i: base 0 + sum_j w_j (base j - base 0), w_j ~ N(0, 0.5^2), moved. */
static void compose(int n_base, int32_t k, const double *B, double *X)
{
    memcpy(X, B, (size_t)k * 3 * sizeof *X);
    for (int j = 1; j < n_base; j++) {
        double w = 0.5 * gauss();
        const double *Bj = B + (size_t)j * k * 3;
        for (int32_t p = 0; p < 3 * k; p++)
            X[p] += w * (Bj[p] - B[p]);
    }
    random_similarity(k, X);
}

static int have_r(void)
{
    return system("command -v Rscript > /dev/null 2>&1") == 0 &&
           system("Rscript -e 'suppressMessages(library(shapes))' > /dev/null 2>&1") == 0;
}

/* Runs R's procGPA on X (n x k x 3); returns its time (or -1) and fills the
 * reference values; *rss_mib the peak memory of the R process. */
static double run_r(int n, int32_t k, const double *X, double *rmsrho, double *percent,
                    double *rho, double *mean, double *rss_mib)
{
    char dir[] = "/tmp/bench_gpa_XXXXXX", in[64], out[64], script[2048];
    if (!mkdtemp(dir))
        return -1;
    snprintf(in, sizeof in, "%s/x.txt", dir);
    snprintf(out, sizeof out, "%s/r.txt", dir);
    const char *src = getenv("ELSA_SOURCE");
    snprintf(script, sizeof script, "%s/analysis/bench_gpa.R", src && *src ? src : ".");
    FILE *f = fopen(in, "w");
    fprintf(f, "%d %d 3\n", n, (int)k);
    for (int64_t r = 0; r < (int64_t)n * k; r++)
        fprintf(f, "%.17g %.17g %.17g\n", X[3 * r], X[3 * r + 1], X[3 * r + 2]);
    fclose(f);
    pid_t pid = fork();
    if (pid == 0) {
        execlp("Rscript", "Rscript", script, in, out, (char *)NULL);
        _exit(127);
    }
    int status = 0;
    struct rusage ru;
    wait4(pid, &status, 0, &ru);
    *rss_mib = ru.ru_maxrss / 1024.0;
    double secs = -1;
    f = fopen(out, "r");
    static char line[1 << 22];
    while (f && fgets(line, sizeof line, f)) {
        char *save, *name = strtok_r(line, " \n", &save), *tok;
        double *dst = !strcmp(name, "seconds") ? &secs
                      : !strcmp(name, "rmsrho") ? rmsrho
                      : !strcmp(name, "percent") ? percent
                      : !strcmp(name, "rho")     ? rho
                      : !strcmp(name, "mshape")  ? mean
                                                 : NULL;
        for (int i = 0; dst && (tok = strtok_r(NULL, " \n", &save)); i++)
            dst[i] = strtod(tok, NULL);
    }
    if (f)
        fclose(f);
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    (void)!system(cmd);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? secs : -1;
}

typedef struct elsa_run {
    double seconds, rmsrho;
    elsa_procrustes_gpa *g;
} elsa_run;

static int run_elsa(int64_t n, int32_t k, const double *X, int n_base, const double *B,
                    elsa_run *r)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_procrustes_set *s = NULL;
    double t0 = elsa_now();
    double *row = X ? NULL : malloc((size_t)k * 3 * sizeof *row);
    int rc = elsa_procrustes_set_alloc(ctx, n, k, 3, &s);
    for (int64_t i = 0; i < n && !rc; i++) {
        const double *Xi = X ? X + i * k * 3 : row;
        if (!X)
            compose(n_base, k, B, row);
        rc = elsa_procrustes_set_put(ctx, s, i, Xi);
    }
    double t1 = elsa_now();
    elsa_procrustes_gpa_options o = elsa_procrustes_gpa_options_default();
    o.n_modes = 5;
    if (!rc)
        rc = elsa_procrustes_gpa_run(ctx, s, &o, &r->g);
    /* with given data the copy + centring counts (R's procGPA centres too) */
    r->seconds = elsa_now() - (X ? t0 : t1);
    if (rc)
        fprintf(stderr, "bench_gpa: %s\n", elsa_context_message(ctx));
    else if (!X)
        printf("  (composing and centring the rows: %.2f s, not counted)\n", t1 - t0);
    elsa_procrustes_set_free(&s);
    elsa_context_free(&ctx);
    free(row);
    return rc;
}

static void compare_with_r(const char *label, int n, int32_t k, const double *X)
{
    elsa_run e = {0};
    if (run_elsa(n, k, X, 0, NULL, &e))
        return;
    double *rho = calloc((size_t)n, sizeof *rho), *mean = calloc((size_t)k * 3, sizeof *mean);
    double rr = 0, pc[10] = {0}, rss = 0;
    double tr = run_r(n, k, X, &rr, pc, rho, mean, &rss);
    const elsa_procrustes_gpa *g = e.g;
    printf("%s: %d shapes x %d landmarks\n", label, n, (int)k);
    printf("  elsa  GPA %.4f s  rmsrho %.10f  percent %.2f %.2f %.2f  (%d sweeps, %d rounds)\n",
           e.seconds, g->rmsrho, g->percent[0], g->percent[1], g->percent[2], g->sweeps,
           g->rounds);
    if (tr < 0) {
        printf("  R procGPA: not run (Rscript or the shapes package missing, or it failed)\n");
    } else {
        double dr = fabs(g->rmsrho - rr) / rr, dp = 0, drho = 0, dm = 0, ms = 0;
        for (int c = 0; c < 10 && c < g->n_pc; c++)
            dp = fmax(dp, fabs(g->percent[c] - pc[c]) / pc[c]);
        for (int i = 0; i < n; i++)
            drho = fmax(drho, fabs(g->rho[i] - rho[i]) / rho[i]);
        for (int q = 0; q < k * 3; q++) {
            dm = fmax(dm, fabs(g->mean[q] - mean[q]));
            ms = fmax(ms, fabs(mean[q]));
        }
        printf("  R     procGPA %.2f s (peak %.0f MiB)  rmsrho %.10f  percent %.2f %.2f %.2f\n",
               tr, rss, rr, pc[0], pc[1], pc[2]);
        printf("  elsa is %.0fx faster; relative differences: rmsrho %.2g, rho %.2g, "
               "percent(1-10) %.2g, mean shape %.2g\n",
               tr / e.seconds, dr, drho, dp, dm / ms);
    }
    elsa_procrustes_gpa_free(&e.g);
    free(rho);
    free(mean);
}

static const char usage[] =
    "usage: bench_gpa [N_FACES (600)]\n"
    "GPA at mesh scale: N_FACES shapes of 11,248 landmarks from the ICT face model\n"
    "(a synthetic stand-in without ../shared/data): time and peak memory; then R's\n"
    "procGPA against elsa on the hand gestures (skipped without Rscript + shapes).\n"
    "ELSA_DATA: the data folder.\n";

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    setvbuf(stdout, NULL, _IOLBF, 0);
    int n_faces = argc > 1 ? atoi(argv[1]) : 600;
    if (argc > 2 || n_faces < 1) {
        fputs(usage, stderr);
        return 1;
    }
    /* 1. mesh scale */
    int n_base = 0, real = 0;
    int32_t k = 0;
    double *B = face_bases(&n_base, &k, &real);
    double rss0 = peak_mib();
    printf("GPA of %d faces x %d landmarks (%s)\n", n_faces, (int)k,
           real ? "ict-face neutral + random identity mixes" : "synthetic stand-in: no ict-face");
    elsa_run e = {0};
    if (run_elsa(n_faces, k, NULL, n_base, B, &e))
        return 1;
    double rss1 = peak_mib();
    printf("  elsa GPA %.2f s, peak memory %.0f MiB (%.0f MiB before the set; data alone "
           "%.0f MiB)\n",
           e.seconds, rss1, rss0, (double)n_faces * k * 3 * 8 / 1048576.0);
    printf("  rmsrho %.6g, percent %.2f %.2f %.2f %.2f, %d sweeps, %d scaling rounds\n",
           e.g->rmsrho, e.g->percent[0], e.g->percent[1], e.g->percent[2], e.g->percent[3],
           e.g->sweeps, e.g->rounds);
    printf("  R procGPA: cannot run at this size (k x k centring matrices: 30 ICT faces "
           "exhausted 24 GiB, DESIGN.md 8)\n");
    elsa_procrustes_gpa_free(&e.g);
    free(B);
    /* 2. against R where R runs */
    if (!have_r()) {
        printf("R comparison skipped: Rscript or the shapes package is missing\n");
        return 0;
    }
    const char *root = getenv("ELSA_DATA");
    char path[2048];
    double *H = NULL;
    int nh = 0;
    int32_t kh = 0;
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    for (int i = 0; root && i < 31; i++) {
        snprintf(path, sizeof path, "%s/hand-gestures/%d.off", root, i);
        elsa_mesh *m = NULL;
        elsa_mesh_file_read_info ri = {0};
        if (elsa_mesh_read(ctx, path, &ro, &m, &ri))
            break;
        if (!H) {
            kh = m->V;
            H = malloc((size_t)31 * (size_t)kh * 3 * sizeof *H);
        }
        memcpy(H + (size_t)i * kh * 3, m->X, (size_t)kh * 3 * sizeof *H);
        nh++;
        elsa_mesh_free(&m);
    }
    elsa_context_free(&ctx);
    if (nh < 31) {
        printf("R comparison skipped: hand-gestures not found under ELSA_DATA\n");
        free(H);
        return 0;
    }
    compare_with_r("hand-gestures", 31, kh, H);
    int n2 = 100;
    double *X = malloc((size_t)n2 * kh * 3 * sizeof *X);
    for (int i = 0; i < n2; i++) { /* convex mixes of two hands, moved */
        int a = (int)(uniform() * 31), b = (int)(uniform() * 31);
        double w = uniform();
        for (int32_t p = 0; p < kh * 3; p++)
            X[(size_t)i * kh * 3 + p] =
                (1 - w) * H[(size_t)a * kh * 3 + p] + w * H[(size_t)b * kh * 3 + p];
        random_similarity(kh, X + (size_t)i * kh * 3);
    }
    compare_with_r("hand mixes", n2, kh, X);
    free(X);
    free(H);
    return 0;
}
