/* bench_pca: PCA of 600 rows through the store, against the bare
 * BLAS dsyrk + LAPACK dsyevr on the same matrix held in memory, in one run.
 *
 *   bench_pca [ict|faces|both] [rows] [modes] [vertices]
 *
 *  ict    600 ICT-face subjects (3 expressions x 200 identities, 11,248
 *         vertices, 33,538 edges) composed from $ELSA_DATA/ict-face; falls
 *         back to synthetic faces of about that size when absent;
 *  faces  600 synthetic faces at the paper's 58k vertices (175k edges).
 * The store is written directly through the store API (no mesh files) in
 * $TMPDIR (or /tmp) and removed afterwards.  For each case it prints the
 * time and GFLOP/s of the Gram step, the whole PCA from the store (read +
 * Gram + eigen + modes; through the spill file as deflated stores do; and
 * with the bending regression), the bare in-memory
 * dsyrk + dsyevr, and the peak resident memory of the PCA above the baseline
 * (getrusage), against the targets: within 1.5x the bare time (medians of
 * three runs each, and the range of the ratio), peak under 2 (N^2 + k E)
 * doubles plus a chunk.  Each case runs in its own process. */
#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "usage.h"
#include "synth.h"

static double peak_mib(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0;
}

/* Current resident set (MiB) from /proc/self/statm. */
static double rss_mib(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, res = 0;
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &res) != 2)
            res = 0;
        fclose(f);
    }
    return (double)res * (double)sysconf(_SC_PAGESIZE) / (1024.0 * 1024.0);
}

enum { BENCH_RUNS = 3 };

static double median3(const double *t)
{
    double a = t[0], b = t[1], c = t[2];
    return a > b ? (b > c ? b : a > c ? c : a) : (a > c ? a : b > c ? c : b);
}

static int die(elsa_context *ctx, const char *what)
{
    fprintf(stderr, "bench_pca: %s: %s\n", what, elsa_context_message(ctx));
    return 1;
}

static int run_case(const char *kind, int rows, int modes, int vertices)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_synth_set *set = NULL;
    char model[4096];
    const char *data = getenv("ELSA_DATA");
    snprintf(model, sizeof model, "%s/ict-face", data && data[0] ? data : "../shared/data");
    int ict = !strcmp(kind, "ict") && access(model, R_OK) == 0;
    double t0 = elsa_now();
    if (ict) {
        elsa_synth_ict_options o = elsa_synth_ict_options_default();
        o.model = model;
        o.subjects = (rows + 2) / 3;
        if (elsa_synth_ict(ctx, &o, &set))
            return die(ctx, "ict");
    } else {
        elsa_synth_faces_options o = elsa_synth_faces_options_default();
        o.subjects = (rows + 2) / 3;
        o.vertices = vertices > 0 ? vertices : !strcmp(kind, "ict") ? 11248 : 58327;
        if (elsa_synth_faces(ctx, &o, &set))
            return die(ctx, "faces");
    }
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t))
        return die(ctx, "topology");
    const char *tmp = getenv("TMPDIR");
    char path[4096];
    snprintf(path, sizeof path, "%s/bench_pca_%s_%d.h5", tmp && tmp[0] ? tmp : "/tmp", kind,
             (int)getpid());
    elsa_store_options so = elsa_store_options_default();
    so.overwrite = 1;
    elsa_store *s = NULL;
    if (elsa_store_create(ctx, path, t, &so, &s))
        return die(ctx, "create");
    double *X = malloc(sizeof(double) * 3 * (size_t)set->V);
    const int n = rows < set->n ? rows : set->n;
    for (int i = 0; i < n; i++) {
        if (elsa_synth_set_positions(ctx, set, i, X) ||
            elsa_store_append(ctx, s, set->names[i], X, NULL))
            return die(ctx, "append");
    }
    free(X);
    if (elsa_store_commit(ctx, &s))
        return die(ctx, "commit");
    /* on disk before timing, as a store made earlier is: writeback of the
     * fresh file's dirty pages otherwise competes with the first run */
    sync();
    const int32_t E = t->E;
    printf("\n== %s: %d rows x %d edges (V %d%s), store written in %.1fs\n", kind, n, E, set->V,
           ict ? ", ICT subjects" : ", synthetic faces", elsa_now() - t0);
    elsa_synth_set_free(&set);
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s))
        return die(ctx, "open");
    elsa_stats_selection *sel = NULL;
    if (elsa_stats_selection_all(ctx, s, &sel))
        return die(ctx, "selection");

    /* 1. elsa's PCA from the store (no bending regression), memory measured */
    const double base_rss = rss_mib(), base_peak = peak_mib();
    elsa_stats_pca_options o = elsa_stats_pca_options_default();
    o.modes = modes;
    o.bending = 0;
    elsa_stats_pca *p = NULL;
    double ta = elsa_now();
    if (elsa_stats_pca_run(ctx, s, sel, &o, &p))
        return die(ctx, "pca");
    double t_pca = elsa_now() - ta;
    double peak = peak_mib();
    double used = (peak > base_peak ? peak : base_peak) - base_rss;
    double budget = 2.0 * ((double)n * n + (double)modes * E) * 8 / (1024.0 * 1024.0);
    /* a chunk: 8 MiB of stripes and a block of rows (PCA's stripes may be
     * larger, up to the size of the modes: inside the 2 k E) */
    double chunk = (double)(((int64_t)8 << 20) + o.data.block_bytes) / (1024.0 * 1024.0);
    double v1 = p->variances[0];
    printf("elsa pca (from the store, k = %d): %.3fs = read %.3fs + Gram pass %.3fs (%.2f "
           "GFLOP/s, reading included in the single pass) + eigen %.3fs + modes %.3fs\n", p->k, t_pca, p->seconds_read, p->seconds_gram,
           p->gram_flops / p->seconds_gram * 1e-9, p->seconds_eigen, p->seconds_modes);
    elsa_stats_pca_free(&p);
    /* two more runs: timings vary from run to run */
    double t_runs[BENCH_RUNS] = {t_pca};
    for (int r = 1; r < BENCH_RUNS; r++) {
        ta = elsa_now();
        if (elsa_stats_pca_run(ctx, s, sel, &o, &p))
            return die(ctx, "pca");
        t_runs[r] = elsa_now() - ta;
        elsa_stats_pca_free(&p);
    }
    t_pca = median3(t_runs);
    printf("elsa pca runs: %.3fs %.3fs %.3fs, median %.3fs\n", t_runs[0], t_runs[1], t_runs[2],
           t_pca);
    /* 2. with the bending regression (one more pass over the angles) */
    o.bending = 1;
    ta = elsa_now();
    if (elsa_stats_pca_run(ctx, s, sel, &o, &p))
        return die(ctx, "pca + bending");
    double t_bend = elsa_now() - ta;
    printf("elsa pca + bending regression: %.3fs (bending pass %.3fs)\n", t_bend,
           p->seconds_bending);
    elsa_stats_pca_free(&p);
    double peak2 = peak_mib() - base_rss;
    /* 1b. the same through the spill file (the path of deflated stores) */
    o.bending = 0;
    o.data.direct = 0;
    ta = elsa_now();
    if (elsa_stats_pca_run(ctx, s, sel, &o, &p))
        return die(ctx, "pca (spill)");
    double t_spill = elsa_now() - ta;
    printf("elsa pca through the spill file (deflated stores): %.3fs = read %.3fs + gram %.3fs + "
           "modes %.3fs; direct reads are %.2fx faster\n", t_spill, p->seconds_read,
           p->seconds_gram, p->seconds_modes, t_spill / t_pca);
    elsa_stats_pca_free(&p);
    o.data.direct = 1;

    /* 3. the bare dsyrk + dsyevr on the matrix in memory */
    double *M = malloc(sizeof(double) * (size_t)n * (size_t)E);
    double *G = calloc((size_t)n * (size_t)n, sizeof(double));
    double *w = malloc(sizeof(double) * (size_t)n);
    double *Z = malloc(sizeof(double) * (size_t)n * (size_t)modes);
    lapack_int *isuppz = malloc(sizeof(lapack_int) * 2 * (size_t)modes);
    double *mu = calloc((size_t)E, sizeof(double));
    if (!M || !G || !w || !Z || !isuppz || !mu) {
        fprintf(stderr, "bench_pca: out of memory for the bare matrix\n");
        return 1;
    }
    double tl = elsa_now();
    if (elsa_store_rows(ctx, s, ELSA_STORE_LENGTHS, 0, n, M))
        return die(ctx, "rows");
    double t_load = elsa_now() - tl;
    for (int i = 0; i < n; i++)
        for (int32_t e = 0; e < E; e++)
            mu[e] += M[(size_t)i * E + e] / n;
    for (int i = 0; i < n; i++)
        for (int32_t e = 0; e < E; e++)
            M[(size_t)i * E + e] -= mu[e];
    double b_runs[BENCH_RUNS], t_syrk = 0, t_eig = 0;
    for (int r = 0; r < BENCH_RUNS; r++) {
        double tb = elsa_now();
        cblas_dsyrk(CblasRowMajor, CblasLower, CblasNoTrans, n, E, 1.0, M, E, 0.0, G, n);
        t_syrk = elsa_now() - tb;
        lapack_int found = 0;
        double te = elsa_now();
        LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'L', n, G, n, 0, 0, n - modes + 1, n, 0,
                       &found, w, Z, modes, isuppz);
        t_eig = elsa_now() - te;
        b_runs[r] = t_syrk + t_eig;
    }
    double bare = median3(b_runs);
    printf("bare dsyrk + dsyevr in memory: runs %.3fs %.3fs %.3fs, median %.3fs; the last = dsyrk "
           "%.3fs (%.2f GFLOP/s) + dsyevr %.3fs (loading the %.0f MiB matrix took %.3fs more)\n",
           b_runs[0], b_runs[1], b_runs[2], bare, t_syrk,
           (double)n * (n + 1) * E / t_syrk * 1e-9, t_eig, (double)n * E * 8 / 1048576.0,
           t_load);
    printf("check: largest variance elsa %.12g, bare %.12g\n", v1, w[modes - 1] / (n - 1));
    printf("time (medians): elsa %.3fs vs bare %.3fs: %.2fx (target <= 1.5x) %s; the runs' range "
           "%.2f-%.2fx; bare incl. loading %.3fs: elsa is %.2fx of that\n", t_pca, bare,
           t_pca / bare, t_pca <= 1.5 * bare ? "MET" : "NOT MET",
           fmin(fmin(t_runs[0], t_runs[1]), t_runs[2]) / fmax(fmax(b_runs[0], b_runs[1]), b_runs[2]),
           fmax(fmax(t_runs[0], t_runs[1]), t_runs[2]) / fmin(fmin(b_runs[0], b_runs[1]), b_runs[2]),
           bare + t_load, t_pca / (bare + t_load));
    printf("memory: peak %.1f MiB above the baseline (%.1f MiB with the bending pass); budget "
           "2 (N^2 + k E) doubles = %.1f MiB plus a chunk (8 MiB of stripes + a block: %.0f MiB) = "
           "%.1f MiB: "
           "%s; the matrix itself is %.0f MiB\n", used, peak2, budget, chunk, budget + chunk,
           used <= budget + chunk ? "MET" : "NOT MET", (double)n * E * 8 / 1048576.0);
    free(M);
    free(G);
    free(w);
    free(Z);
    free(isuppz);
    free(mu);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    unlink(path);
    elsa_topology_free(&t);
    elsa_context_free(&ctx);
    return 0;
}

static const char usage[] =
    "usage: bench_pca [ict|faces|both] [ROWS (600)] [MODES (10)] [VERTICES]\n"
    "PCA of ROWS rows through the store against bare in-memory dsyrk + dsyevr on\n"
    "the same matrix, in one run: times, GFLOP/s, their ratio (target within\n"
    "1.5x) and the peak memory. ict: ICT faces (synthetic without the data);\n"
    "faces: synthetic faces of 58k vertices. ELSA_DATA: the data folder.\n";

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    const char *which = argc > 1 ? argv[1] : "both";
    int rows = argc > 2 ? atoi(argv[2]) : 600;
    int modes = argc > 3 ? atoi(argv[3]) : 10;
    int vertices = argc > 4 ? atoi(argv[4]) : 0;
    if (rows < 3 || modes < 1 || modes > rows - 1 ||
        (strcmp(which, "ict") && strcmp(which, "faces") && strcmp(which, "both"))) {
        fputs(usage, stderr);
        fputs("(ROWS >= 3, 1 <= MODES < ROWS)\n", stderr);
        return 1;
    }
    int rc = 0;
    const char *cases[2] = {"ict", "faces"};
    for (int k = 0; k < 2; k++) {
        if (strcmp(which, cases[k]) && strcmp(which, "both"))
            continue;
        /* each case in its own process: the peak memory is that case's own */
        fflush(stdout);
        pid_t pid = fork();
        if (pid == 0) {
            /* warm BLAS up (thread pool, buffers) so neither side pays it */
            double a[64 * 64], c[64 * 64];
            for (int i = 0; i < 64 * 64; i++)
                a[i] = 1.0 / (1 + i);
            cblas_dsyrk(CblasRowMajor, CblasLower, CblasNoTrans, 64, 64, 1.0, a, 64, 0.0, c, 64);
            int r = run_case(cases[k], rows, modes, vertices);
            fflush(stdout);
            _exit(r);
        }
        int st = 0;
        if (pid < 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st))
            rc = 1;
    }
    return rc;
}
