/* bench_embed: the embedder on the paper's sizes.
 *
 * For synthetic ellipsoids of about 2.5k, 10k, 16k and 58k vertices (closed
 * and open; datasets-synthetic `bend`), pose A straight, pose B bent by 60
 * degrees and deformed by a smooth field of amplitude 0.08 (so that lengths
 * change non-isometrically), two tasks per mesh and solver:
 *   midpoint  -- embed the midpoint of poses A and B
 *                (lengths and bending angles averaged), not exactly
 *                realisable: quality against the floor, the best direct
 *                least-squares fit of positions to the same lengths started
 *                from the straight pose (DESIGN.md section 4);
 *   reembed   -- pose B's own lengths from its bending angles
 *                perturbed by 0.05 rad (uniform, seeded): exactly realisable;
 *                embedded without a reference mesh (pose B would be the
 *                answer), aligned to pose B afterwards; a third row, gn+repair,
 *                with up to 6 local repairs of a stalled solve
 *                (elsa_embed_options.repair_rounds, embed/repair.h).
 * Printed per case: stage times, iterations, closure energy, rms_rel,
 * max_rel, the time to reach closure energy 1e-6 and 1e-12, the speed-up of
 * Gauss-Newton over the L-BFGS baseline in the same run, and the peak memory
 * (each case runs in its own process).  One BLAS thread ("one core").
 *
 * usage: bench_embed [--sizes 2500,10000,16000,58000] [--lbfgs-seconds S]
 *                    [--csv FILE]
 * Re-embedding from several noise levels, and on the shared real meshes:
 * analysis/bench_reembed.c.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "elsa.h"
#include "synth.h"

extern void openblas_set_num_threads(int) __attribute__((weak));

typedef struct row {
    char mesh[64], task[16], solver[16];
    int V, iterations, factorizations, converged, flipped, repairs;
    double e_unrepaired;
    double e0, energy, energy_final, rms, mx, rms_floor, mx_floor;
    double t_analysis, t_dihedral, t_frames, t_positions, t_polish, t_total;
    double t1e6, t1e12, align;
    double time_to[ELSA_DECADES];
    long peak_kb;
} row;

/* The solver argument of run_case beyond the dihedral methods: Gauss-Newton
 * with local repairs of a stalled solve. */
enum { BENCH_GN_REPAIR = 100 };

static void die(const elsa_context *ctx, const char *what)
{
    fprintf(stderr, "bench_embed: %s: %s\n", what, elsa_context_message(ctx));
    exit(1);
}

/* Runs one case in this process and fills r. */
static void run_case(const elsa_topology *t, const double *XA, const double *XB, int task,
                     int solver, double lbfgs_seconds, row *r)
{
    elsa_context *ctx = elsa_context_alloc();
    const int32_t E = t->E, V = t->V;
    double *LA = malloc(sizeof(double) * E), *LB = malloc(sizeof(double) * E);
    double *bA = malloc(sizeof(double) * E), *bB = malloc(sizeof(double) * E);
    double *L = malloc(sizeof(double) * E), *beta = malloc(sizeof(double) * E);
    double *X = malloc(sizeof(double) * 3 * V), *Xf = malloc(sizeof(double) * 3 * V);
    elsa_mesh_edge_lengths(t, XA, LA);
    elsa_mesh_edge_lengths(t, XB, LB);
    elsa_mesh_bending_angles(t, XA, bA);
    elsa_mesh_bending_angles(t, XB, bB);
    const double *ref = XA;
    if (task == 0) {
        const double *Ls[2] = {LA, LB}, *Bs[2] = {bA, bB};
        double w[2] = {0.5, 0.5};
        if (elsa_interp_combine(ctx, E, 2, Ls, Bs, w, 0, L, beta, NULL))
            die(ctx, "combine");
    } else {
        uint64_t seed = 12345;
        memcpy(L, LB, sizeof(double) * E);
        for (int32_t e = 0; e < E; e++)
            beta[e] = bB[e] + 0.05 * (2 * elsa_splitmix64_uniform(&seed) - 1);
        /* no reference: pose B is the answer, and a poor dihedral solve would
         * be rescued by polishing from it (the embedder's fallback); the
         * result is aligned to pose B afterwards, below */
        ref = NULL;
    }
    elsa_embed_options o = elsa_embed_options_default();
    o.dihedral.method = solver == BENCH_GN_REPAIR ? ELSA_DIHEDRAL_GAUSS_NEWTON : solver;
    if (solver == BENCH_GN_REPAIR)
        o.repair_rounds = 6;
    if (solver == ELSA_DIHEDRAL_LBFGS)
        o.dihedral.max_seconds = lbfgs_seconds;
    elsa_embed_result res;
    if (elsa_embed(ctx, t, L, beta, ref, &o, X, &res))
        die(ctx, "embed");
    r->iterations = res.dihedral.iterations + res.repair_iterations;
    r->repairs = res.repairs;
    r->e_unrepaired = res.closure_energy_unrepaired;
    r->factorizations = res.dihedral.factorizations + res.repair_factorizations;
    r->converged = res.converged;
    r->flipped = res.flipped;
    r->e0 = res.dihedral.energy_initial;
    r->energy = res.closure_energy;
    r->energy_final = res.closure_energy_final;
    r->rms = res.rms_rel;
    r->mx = res.max_rel;
    r->t_analysis = res.seconds_analysis;
    r->t_dihedral = res.seconds_dihedral;
    r->t_frames = res.seconds_frames;
    r->t_positions = res.seconds_positions;
    r->t_polish = res.seconds_polish;
    r->t_total = res.seconds_total + res.seconds_analysis;
    r->t1e6 = res.dihedral.time_to_1e6;
    r->t1e12 = res.dihedral.time_to_1e12;
    memcpy(r->time_to, res.dihedral.time_to, sizeof r->time_to);
    r->align = res.align_rms;
    r->rms_floor = r->mx_floor = -1;
    if (task == 0 && solver == ELSA_DIHEDRAL_GAUSS_NEWTON) {
        /* the floor: positions fitted to the same lengths from pose A */
        elsa_embed_polisher *p = NULL;
        if (elsa_embed_polisher_alloc(ctx, t, &p))
            die(ctx, "polisher");
        memcpy(Xf, XA, sizeof(double) * 3 * V);
        elsa_embed_polish_options po = elsa_embed_polish_options_default();
        po.max_iterations = 60;
        po.stall_tol = 1e-2;
        po.stall_window = 5;
        if (elsa_embed_polish(ctx, p, L, Xf, &po, NULL))
            die(ctx, "floor");
        elsa_embed_length_errors(t, Xf, L, &r->rms_floor, &r->mx_floor, NULL, NULL);
        elsa_embed_polisher_free(&p);
    } else if (task == 1) {
        double rms = 0;
        elsa_rigid_align(ctx, V, X, XB, &rms);
        r->align = rms;
    }
    free(LA), free(LB), free(bA), free(bB), free(L), free(beta), free(X), free(Xf);
    elsa_context_free(&ctx);
}

/* Forks so each case's peak memory is its own. */
static void run_isolated(const elsa_topology *t, const double *XA, const double *XB, int task,
                         int solver, double lbfgs_seconds, row *r)
{
    int fd[2];
    if (pipe(fd)) {
        perror("pipe");
        exit(1);
    }
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        run_case(t, XA, XB, task, solver, lbfgs_seconds, r);
        ssize_t w = write(fd[1], r, sizeof *r);
        _exit(w == (ssize_t)sizeof *r ? 0 : 1);
    }
    close(fd[1]);
    ssize_t got = read(fd[0], r, sizeof *r);
    close(fd[0]);
    int status;
    struct rusage ru;
    wait4(pid, &status, 0, &ru);
    if (got != (ssize_t)sizeof *r || !WIFEXITED(status) || WEXITSTATUS(status)) {
        fprintf(stderr, "bench_embed: case failed\n");
        exit(1);
    }
    r->peak_kb = ru.ru_maxrss;
}

/* "1.23" or "never" for a time-to-threshold. */
static const char *seconds(char *buf, double t)
{
    if (t < 0)
        return "never";
    snprintf(buf, 16, "%.2f", t);
    return buf;
}

static void print_row(FILE *f, const row *r, int csv)
{
    if (csv) {
        fprintf(f, "%s,%s,%s,%d,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.4f,%.4f,%.4f,"
                   "%.4f,%.4f,%.4f,%.4f,%.4f,%.6g,%ld\n",
                r->mesh, r->task, r->solver, r->V, r->iterations, r->factorizations, r->converged,
                r->e0, r->energy, r->energy_final, r->rms, r->mx, r->rms_floor, r->mx_floor,
                r->flipped, r->t_analysis, r->t_dihedral, r->t_frames, r->t_positions,
                r->t_polish, r->t_total, r->t1e6, r->t1e12, r->align, r->peak_kb);
        return;
    }
    fprintf(f, "%-14s %-8s %-6s %6d %4d %4d %9.2e %9.2e %9.2e %9.2e", r->mesh, r->task,
            r->solver, r->V, r->iterations, r->factorizations, r->energy, r->energy_final, r->rms,
            r->mx);
    if (r->mx_floor >= 0)
        fprintf(f, " %9.2e", r->mx_floor);
    else
        fprintf(f, " %9s", "-");
    fprintf(f, " %7.2f %7.2f %7.2f %7.2f %7.2f", r->t_analysis, r->t_dihedral, r->t_frames,
            r->t_polish, r->t_total);
    char a[16], b[16];
    fprintf(f, " %7s %7s", seconds(a, r->t1e6), seconds(b, r->t1e12));
    fprintf(f, " %6.0f\n", r->peak_kb / 1024.0);
}

static const char *header_text =
    "mesh           task     solver      V  its fact   closure    final     rms_rel   max_rel  "
    "floor_max analysis dihedral frames  polish   total  t(1e-6) t(1e-12) peakMB\n";
static const char *header_csv =
    "mesh,task,solver,V,iterations,factorizations,converged,energy_initial,closure_energy,"
    "closure_energy_final,rms_rel,max_rel,floor_rms_rel,floor_max_rel,flipped,t_analysis,"
    "t_dihedral,t_frames,t_positions,t_polish,t_total,t_1e-6,t_1e-12,align_rms,peak_kb\n";

/* The speed-up of Gauss-Newton over L-BFGS: time to reach the lowest energy
 * decade both reached. */
static void print_speedup(const row *gn, const row *lb)
{
    int k = -1;
    for (int d = 0; d < ELSA_DECADES; d++)
        if (gn->time_to[d] >= 0 && lb->time_to[d] >= 0)
            k = d;
    char a[16], b[16];
    printf("  speed-up %s %s: to 1e-6 GN %s s, L-BFGS %s s", gn->mesh, gn->task,
           seconds(a, gn->t1e6), seconds(b, lb->t1e6));
    if (gn->t1e6 > 0 && lb->t1e6 >= 0)
        printf(" (x%.1f)", lb->t1e6 / gn->t1e6);
    else if (gn->t1e6 >= 0 && lb->t1e6 < 0)
        printf(" (L-BFGS never within its time limit)");
    if (k >= 0 && gn->time_to[k] > 0)
        printf("; to 1e-%d: x%.1f", k, lb->time_to[k] / gn->time_to[k]);
    printf("; final energy GN %.2e, L-BFGS %.2e\n", gn->energy, lb->energy);
}

static int parse_sizes(const char *text, int *sizes, int max)
{
    int n = 0;
    const char *p = text;
    while (*p && n < max) {
        char *end;
        long v = strtol(p, &end, 10);
        if (end == p || v < 12)
            return -1;
        sizes[n++] = (int)v;
        p = *end == ',' ? end + 1 : end;
    }
    return n;
}

/* One row: the case run in its own process, printed (and to csv). */
static void bench_row(const elsa_topology *t, const double *XA, const double *XB,
                      const char *mesh, int task, int solver, const char *solver_name,
                      double lbfgs_s, FILE *csv, row *r)
{
    memset(r, 0, sizeof *r);
    snprintf(r->mesh, sizeof r->mesh, "%s", mesh);
    snprintf(r->task, sizeof r->task, "%s", task ? "reembed" : "midpoint");
    snprintf(r->solver, sizeof r->solver, "%s", solver_name);
    r->V = t->V;
    run_isolated(t, XA, XB, task, solver, lbfgs_s, r);
    print_row(stdout, r, 0);
    if (csv)
        print_row(csv, r, 1);
    fflush(stdout);
}

static void bench_set(const char *name, const elsa_synth_set *set, int open, double lbfgs_s,
                      FILE *csv)
{
    elsa_context *ctx = elsa_context_alloc();
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t))
        die(ctx, "topology");
    double *XA = malloc(sizeof(double) * 3 * set->V), *XB = malloc(sizeof(double) * 3 * set->V);
    if (elsa_synth_set_positions(ctx, set, 0, XA) ||
        elsa_synth_set_positions(ctx, set, set->n - 1, XB))
        die(ctx, "positions");
    /* The arc bend keeps the midpoint realisable; a smooth non-isometric
     * deformation of the bent pose makes it a real compromise. */
    elsa_synth_bend_deform(set->V, XB);
    {
        double *LA = malloc(sizeof(double) * t->E), *LB = malloc(sizeof(double) * t->E);
        elsa_mesh_edge_lengths(t, XA, LA);
        elsa_mesh_edge_lengths(t, XB, LB);
        double mx = 0, s2 = 0;
        for (int32_t e = 0; e < t->E; e++) {
            double d = fabs(LB[e] - LA[e]) / LA[e];
            mx = fmax(mx, d);
            s2 += d * d;
        }
        printf("%s%s: the two poses' lengths differ by max %.3g, rms %.3g (relative)\n", name,
               open ? "-open" : "", mx, sqrt(s2 / t->E));
        free(LA);
        free(LB);
    }
    char mesh[64];
    snprintf(mesh, sizeof mesh, "%s%s", name, open ? "-open" : "");
    for (int task = 0; task < 2; task++) {
        row rows[2];
        bench_row(t, XA, XB, mesh, task, ELSA_DIHEDRAL_GAUSS_NEWTON, "gn", lbfgs_s, csv, &rows[0]);
        bench_row(t, XA, XB, mesh, task, ELSA_DIHEDRAL_LBFGS, "lbfgs", lbfgs_s, csv, &rows[1]);
        print_speedup(&rows[0], &rows[1]);
        if (task == 1) {
            printf("  reembed %s: aligned RMS distance to the original %.3g (mesh size ~5)\n",
                   mesh, rows[0].align);
            row rr;
            bench_row(t, XA, XB, mesh, task, BENCH_GN_REPAIR, "gn+repair", lbfgs_s, csv, &rr);
            printf("  reembed %s with repairs: closure %.3g -> %.3g (%d repairs kept), aligned RMS "
                   "distance to the original %.3g\n", mesh, rr.e_unrepaired, rr.energy,
                   rr.repairs, rr.align);
            fflush(stdout);
        }
    }
    free(XA);
    free(XB);
    elsa_topology_free(&t);
    elsa_context_free(&ctx);
}

int main(int argc, char **argv)
{
    int sizes[8] = {2500, 10000, 16000, 58000}, nsizes = 4;
    double lbfgs_s = 120;
    const char *csv_path = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--sizes") && i + 1 < argc) {
            nsizes = parse_sizes(argv[++i], sizes, 8);
            if (nsizes < 1) {
                fprintf(stderr, "bench_embed: --sizes needs numbers >= 12\n");
                return 1;
            }
        } else if (!strcmp(argv[i], "--lbfgs-seconds") && i + 1 < argc) {
            lbfgs_s = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--csv") && i + 1 < argc) {
            csv_path = argv[++i];
        } else {
            int help = !strcmp(argv[i], "--help") || !strcmp(argv[i], "-h");
            fprintf(help ? stdout : stderr,
                    "usage: bench_embed [--sizes N,...] [--lbfgs-seconds S] [--csv FILE]\n"
                    "The embedder on synthetic meshes of the paper's sizes, closed and open:\n"
                    "the midpoint of two poses and a re-embedding from 0.05-rad noise, by\n"
                    "Gauss-Newton against the L-BFGS baseline (one process per case).\n"
                    "  --sizes N,...       vertex counts (2500,10000,16000,58000)\n"
                    "  --lbfgs-seconds S   time limit of each L-BFGS case (120)\n"
                    "  --csv FILE          also write the rows as CSV\n");
            return help ? 0 : 1;
        }
    }
    if (openblas_set_num_threads)
        openblas_set_num_threads(1);
    FILE *csv = csv_path ? fopen(csv_path, "w") : NULL;
    if (csv_path && !csv) {
        perror(csv_path);
        return 1;
    }
    if (csv)
        fputs(header_csv, csv);
    printf("elsa %s bench_embed: one BLAS thread, L-BFGS limited to %.0f s per case\n",
           elsa_version(), lbfgs_s);
    printf("paper (Table 1, SciPy L-BFGS-B): arm 2,502 V 3.9 min; hand 10,000 V 9.1 min; face "
           "58,327 V 20.6 min\n\n");
    fputs(header_text, stdout);
    for (int i = 0; i < nsizes; i++)
        for (int open = 0; open < 2; open++) {
            elsa_context *ctx = elsa_context_alloc();
            elsa_synth_shape_options so = elsa_synth_shape_options_default();
            so.vertices = sizes[i];
            so.open = open;
            so.steps = 2;
            so.angle = 60;
            elsa_synth_set *set = NULL;
            if (elsa_synth_bend(ctx, &so, &set))
                die(ctx, "synth bend");
            char name[32];
            snprintf(name, sizeof name, "bend%d", set->V);
            bench_set(name, set, open, lbfgs_s, csv);
            elsa_synth_set_free(&set);
            elsa_context_free(&ctx);
        }
    if (csv)
        fclose(csv);
    return 0;
}
