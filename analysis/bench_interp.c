/* bench_interp: sequences against the interpolation targets (the paper's
 * Fig. 12).
 *
 * For each set -- two poses of the horse (../shared/data/horse-poses), two
 * hand gestures (hand-gestures), the synthetic arm straight -> arc-bent
 * (datasets-synthetic, V ~ 2500) and the synthetic bent ellipsoid of 10242
 * vertices (the 10k timing) -- a sequence of N frames (100) from pose A to
 * pose B, made
 *   (a) full:   every frame embedded (warm start, one embedder),
 *   (b) key20:  key frames every 20 frames, reconstruction in between,
 *   (c) vertex: linear interpolation of the aligned positions,
 * and, every --floor-every frames, the floor (DESIGN.md section 4): a direct
 * least-squares fit of positions to the frame's target lengths started from
 * the vertex-interpolated mesh (elsa_embed_polish, many iterations).
 * Quality against the frame's interpolated target lengths: max_rel, rms_rel
 * (and rms_rel_edge), closure energy, volume (closed meshes), flips, time.
 * Per-frame rows go to a CSV (--csv, default bench_interp.csv); a summary
 * table goes to stdout.  Targets: max_rel < 5 % and rms_rel < 0.5 % at every
 * frame of (a) and (b); 100 frames of a ~10k-vertex mesh in under 60 s.
 *
 * Usage: bench_interp [--frames N] [--key K] [--csv PATH] [--sets LIST]
 *          [--floor-every M] [--floor-iterations I] [--horse A,B] [--hand A,B]
 * Sets: horse, hand, arm, bend10k (default all); real sets are skipped with
 * a message when ELSA_DATA (or ../shared/data) lacks them. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "usage.h"
#include "cli.h"
#include "elsa.h"
#include "synth.h"

typedef struct frame_row {
    double max_rel, rms_rel, rms_rel_edge, closure, volume, seconds;
    int flipped, kind;
} frame_row;

enum { M_FULL, M_KEY, M_VERTEX, M_FLOOR, N_MODES };
static const char *mode_name[N_MODES] = {"full", "key", "vertex", "floor"};

typedef struct run_summary {
    double max_max_rel, max_rms_rel, max_rms_rel_edge, max_closure, total_seconds;
    double vol_min, vol_max;
    int worst_frame, frames, flips;
} run_summary;

static int die(elsa_context *ctx, const char *what)
{
    fprintf(stderr, "bench_interp: %s: %s\n", what, elsa_context_message(ctx));
    return 1;
}

static const char *data_root(char *buf, size_t size)
{
#ifndef BENCH_DATA_DIR
#define BENCH_DATA_DIR "../shared/data"
#endif
    const char *env = getenv("ELSA_DATA");
    snprintf(buf, size, "%s", env && *env ? env : BENCH_DATA_DIR);
    return buf;
}

/* Runs one mode over the path; rows[i] per frame. */
static int run_mode(elsa_context *ctx, const elsa_topology *t, const double *const *X,
                    const elsa_interp_path *path, int mode, int key, frame_row *rows,
                    double *Xvert_all, double *L_all, double *analysis)
{
    elsa_interp_options o = elsa_interp_options_default();
    o.mode = mode == M_VERTEX ? ELSA_INTERP_VERTEX : ELSA_INTERP_EMBED;
    o.keyframe_every = mode == M_KEY ? key : 1;
    elsa_interp *s = NULL;
    int rc = elsa_interp_alloc(ctx, t, 2, X, &o, &s);
    if (!rc)
        rc = elsa_interp_start(ctx, s, path);
    const size_t V3 = 3 * (size_t)t->V, E = (size_t)t->E;
    double *Xf = malloc(sizeof(double) * V3);
    if (!Xf)
        rc = elsa_error(ctx, ELSA_ENOMEM, "out of memory");
    *analysis = s ? elsa_interp_seconds_analysis(s) : 0;
    for (int32_t i = 0; !rc && i < path->n; i++) {
        elsa_interp_frame r;
        double *L = L_all ? L_all + i * E : NULL;
        rc = elsa_interp_next(ctx, s, Xf, L, &r);
        if (rc)
            break;
        rows[i] = (frame_row){r.max_rel, r.rms_rel, r.rms_rel_edge, r.closure_energy,
                              r.volume, r.seconds, r.flipped, r.kind};
        if (Xvert_all)
            memcpy(Xvert_all + i * V3, Xf, sizeof(double) * V3);
    }
    free(Xf);
    elsa_interp_free(&s);
    return rc;
}

static void summarise(const frame_row *rows, int n, int stride, run_summary *s)
{
    memset(s, 0, sizeof *s);
    s->vol_min = INFINITY;
    s->vol_max = -INFINITY;
    s->worst_frame = -1;
    for (int i = 0; i < n; i += stride) {
        const frame_row *r = &rows[i];
        if (r->max_rel > s->max_max_rel) {
            s->max_max_rel = r->max_rel;
            s->worst_frame = i;
        }
        s->max_rms_rel = fmax(s->max_rms_rel, r->rms_rel);
        s->max_rms_rel_edge = fmax(s->max_rms_rel_edge, r->rms_rel_edge);
        s->max_closure = fmax(s->max_closure, r->closure);
        s->total_seconds += r->seconds;
        if (!isnan(r->volume)) {
            s->vol_min = fmin(s->vol_min, r->volume);
            s->vol_max = fmax(s->vol_max, r->volume);
        }
        if (r->flipped > 0)
            s->flips += r->flipped;
        s->frames++;
        if (stride > 1 && i < n - 1 && i + stride > n - 1)
            i = n - 1 - stride; /* always include the last frame */
    }
}

typedef struct bench_opts {
    int frames, key, floor_every, floor_iterations;
    FILE *csv;
} bench_opts;

/* One set's runs: per mode the rows of every frame, wall and CPU seconds
 * and the one-time analysis; the vertex mode's frames and every frame's
 * targets for the floor. */
typedef struct bench_run {
    const elsa_topology *t;
    int n;
    frame_row *rows[N_MODES];
    double *Xvert, *Lall;          /* n x 3V, n x E */
    double secs[N_MODES], cpu[N_MODES], analysis[N_MODES];
} bench_run;

/* The floor, from the vertex-interpolated mesh of every floor_every-th
 * frame (and the last): a direct polish to the frame's targets. */
static int run_floor(elsa_context *ctx, const bench_opts *bo, bench_run *b)
{
    const elsa_topology *t = b->t;
    const int n = b->n;
    const size_t V3 = 3 * (size_t)t->V, E = (size_t)t->E;
    elsa_embed_polisher *pol = NULL;
    int rc = elsa_embed_polisher_alloc(ctx, t, &pol);
    elsa_embed_polish_options po = elsa_embed_polish_options_default();
    po.max_iterations = bo->floor_iterations;
    po.stall_tol = 1e-12;
    double t0 = elsa_now();
    for (int i = 0; !rc && i < n; i++) {
        if (i % bo->floor_every && i != n - 1) {
            b->rows[M_FLOOR][i].max_rel = NAN;
            continue;
        }
        double t1 = elsa_now();
        double *Xi = b->Xvert + i * V3, *Li = b->Lall + i * E;
        rc = elsa_embed_polish(ctx, pol, Li, Xi, &po, NULL);
        frame_row *r = &b->rows[M_FLOOR][i];
        elsa_embed_length_errors(t, Xi, Li, &r->rms_rel, &r->max_rel, &r->rms_rel_edge, NULL);
        r->volume = t->n_boundary_edges ? NAN : elsa_mesh_volume(t, Xi);
        r->closure = NAN;
        r->flipped = -1;
        r->seconds = elsa_now() - t1;
    }
    b->secs[M_FLOOR] = elsa_now() - t0;
    elsa_embed_polisher_free(&pol);
    return rc;
}

/* Every mode along the linear path from A to B, then the floor. */
static int run_modes(elsa_context *ctx, const bench_opts *bo, const elsa_mesh *A,
                     const elsa_mesh *B, bench_run *b)
{
    elsa_interp_path *path = NULL;
    const double *X[2] = {A->X, B->X};
    int rc = elsa_interp_path_linear(ctx, b->n, 0, 1, &path);
    for (int m = 0; !rc && m < M_FLOOR; m++) {
        double t0 = elsa_now();
        clock_t c0 = clock();
        rc = run_mode(ctx, b->t, X, path, m, bo->key, b->rows[m],
                      m == M_VERTEX ? b->Xvert : NULL, m == M_VERTEX ? b->Lall : NULL,
                      &b->analysis[m]);
        b->secs[m] = elsa_now() - t0;
        b->cpu[m] = (double)(clock() - c0) / CLOCKS_PER_SEC;
    }
    if (!rc)
        rc = run_floor(ctx, bo, b);
    elsa_interp_path_free(&path);
    return rc;
}

static void write_rows(const bench_opts *bo, const char *name, const bench_run *b)
{
    const int n = b->n;
    for (int i = 0; i < n; i++)
        for (int m = 0; m < N_MODES; m++) {
            const frame_row *r = &b->rows[m][i];
            if (isnan(r->max_rel))
                continue;
            fprintf(bo->csv, "%s,%d,%.6f,%s,%.9g,%.9g,%.9g,%.9g,%.12g,%d,%.6f\n", name, i,
                    (double)i / (n - 1), m == M_KEY && r->kind == ELSA_FRAME_FILL ? "key_fill"
                                         : mode_name[m],
                    r->max_rel, r->rms_rel, r->rms_rel_edge, r->closure, r->volume, r->flipped,
                    r->seconds);
        }
    fflush(bo->csv);
}

/* The table of the modes, and how far the full embedding is above the floor. */
static void print_modes(const bench_opts *bo, const bench_run *b, run_summary *sm)
{
    const int n = b->n;
    printf("%-7s %9s %9s %10s %10s %8s %9s %9s %6s\n", "mode", "max_rel", "rms_rel",
           "rms_edge", "closure", "worst@", "s/frame", "total s", "flips");
    for (int m = 0; m < N_MODES; m++) {
        summarise(b->rows[m], n, m == M_FLOOR ? bo->floor_every : 1, &sm[m]);
        printf("%-7s %8.4f%% %8.4f%% %9.4f%% %10.3g %8d %9.4f %9.2f %6d\n", mode_name[m],
               100 * sm[m].max_max_rel, 100 * sm[m].max_rms_rel, 100 * sm[m].max_rms_rel_edge,
               m == M_FLOOR ? NAN : sm[m].max_closure, sm[m].worst_frame,
               sm[m].total_seconds / sm[m].frames, b->secs[m] + b->analysis[m] * 0,
               sm[m].flips);
    }
    printf("(total s: wall time of the whole run incl. the one-time analysis: full %.2f s of "
           "which analysis %.2f s)\n", b->secs[M_FULL], b->analysis[M_FULL]);
    /* the floor beside elsa, frame by frame where computed */
    double worst_gap = 0;
    int gap_frame = -1;
    for (int i = 0; i < n; i++) {
        if (isnan(b->rows[M_FLOOR][i].max_rel))
            continue;
        double gap = b->rows[M_FULL][i].max_rel - b->rows[M_FLOOR][i].max_rel;
        if (gap > worst_gap) {
            worst_gap = gap;
            gap_frame = i;
        }
    }
    printf("floor vs full: max_rel of full exceeds the floor by at most %.4f%% (frame %d)\n",
           100 * worst_gap, gap_frame);
}

/* Every tenth frame (and the last) of every mode, and the volumes. */
static void print_frames(const bench_run *b, const run_summary *sm, const elsa_mesh *A,
                         const elsa_mesh *B)
{
    const int n = b->n;
    const elsa_topology *t = b->t;
    frame_row *const *rows = b->rows;
    printf("frame   t     full max/rms        key max/rms         vertex max/rms      floor "
           "max/rms\n");
    for (int i = 0; i < n; i += n / 10 > 0 ? n / 10 : 1) {
        int j = i;
        printf("%5d %5.2f", j, (double)j / (n - 1));
        for (int m = 0; m < N_MODES; m++) {
            if (isnan(rows[m][j].max_rel))
                printf("   %8s %8s", "-", "-");
            else
                printf("   %7.3f%% %7.4f%%", 100 * rows[m][j].max_rel, 100 * rows[m][j].rms_rel);
        }
        printf("\n");
        if (i + n / 10 > n - 1 && i != n - 1)
            i = n - 1 - (n / 10 > 0 ? n / 10 : 1);
    }
    double vA = t->n_boundary_edges ? NAN : elsa_mesh_volume(t, A->X);
    double vB = t->n_boundary_edges ? NAN : elsa_mesh_volume(t, B->X);
    if (!isnan(vA)) {
        printf("volume: A %.6g  B %.6g;  along the path  full %.6g..%.6g  key %.6g..%.6g  "
               "vertex %.6g..%.6g  (vertex at t = 0.5: %.6g, full: %.6g)\n",
               vA, vB, sm[M_FULL].vol_min, sm[M_FULL].vol_max, sm[M_KEY].vol_min,
               sm[M_KEY].vol_max, sm[M_VERTEX].vol_min, sm[M_VERTEX].vol_max,
               rows[M_VERTEX][n / 2].volume, rows[M_FULL][n / 2].volume);
    }
}

/* The targets met or missed (clears *all_ok when missed where the floor
 * meets them), and the times. */
static void print_verdict(const bench_run *b, const run_summary *sm, int *all_ok)
{
    int ok_a = sm[M_FULL].max_max_rel < 0.05 && sm[M_FULL].max_rms_rel < 0.005;
    int ok_b = sm[M_KEY].max_max_rel < 0.05 && sm[M_KEY].max_rms_rel < 0.005;
    int floor_ok = sm[M_FLOOR].max_max_rel < 0.05 && sm[M_FLOOR].max_rms_rel < 0.005;
    printf("targets (max_rel < 5%%, rms_rel < 0.5%% every frame): full %s, key %s; the floor "
           "itself %s\n", ok_a ? "MET" : "missed", ok_b ? "MET" : "missed",
           floor_ok ? "meets them" : "does NOT meet them (targets not realisable)");
    if (!(ok_a && ok_b) && floor_ok)
        *all_ok = 0;
    printf("time: %d frames, full %.2f s wall / %.2f s CPU (%.3f s/frame + analysis %.2f s), "
           "key %.2f s wall / %.2f s CPU, vertex %.2f s\n", b->n, b->secs[M_FULL],
           b->cpu[M_FULL], sm[M_FULL].total_seconds / b->n, b->analysis[M_FULL],
           b->secs[M_KEY], b->cpu[M_KEY], b->secs[M_VERTEX]);
}

/* The sequences from A to B (of one connectivity: read as a set, or made by
 * the synthesiser from one template). */
static int bench_set(elsa_context *ctx, const char *name, const elsa_mesh *A, const elsa_mesh *B,
                     const bench_opts *bo, int *all_ok)
{
    elsa_topology *t = NULL;
    if (elsa_topology_alloc(ctx, A->V, A->F, A->faces, &t))
        return die(ctx, name);
    bench_run b;
    memset(&b, 0, sizeof b);
    b.t = t;
    b.n = bo->frames;
    for (int m = 0; m < N_MODES; m++)
        b.rows[m] = calloc((size_t)b.n, sizeof(frame_row));
    b.Xvert = malloc(sizeof(double) * 3 * (size_t)t->V * (size_t)b.n);
    b.Lall = malloc(sizeof(double) * (size_t)t->E * (size_t)b.n);
    printf("\n== %s: V %d E %d F %d, %s, %d frames ==\n", name, t->V, t->E, t->F,
           t->n_boundary_edges ? "open" : "closed", b.n);
    fflush(stdout);
    int rc = run_modes(ctx, bo, A, B, &b);
    if (rc) {
        die(ctx, name);
    } else {
        run_summary sm[N_MODES];
        write_rows(bo, name, &b);
        print_modes(bo, &b, sm);
        print_frames(&b, sm, A, B);
        print_verdict(&b, sm, all_ok);
    }
    for (int m = 0; m < N_MODES; m++)
        free(b.rows[m]);
    free(b.Xvert);
    free(b.Lall);
    elsa_topology_free(&t);
    return rc ? 1 : 0;
}

static int bench_files(elsa_context *ctx, const char *name, const char *dir, const char *a,
                       const char *b, const bench_opts *bo, int *all_ok)
{
    char root[2048], pa[4096], pb[4096];
    data_root(root, sizeof root);
    snprintf(pa, sizeof pa, "%s/%s/%s", root, dir, a);
    snprintf(pb, sizeof pb, "%s/%s/%s", root, dir, b);
    struct stat st;
    if (stat(pa, &st) || stat(pb, &st)) {
        printf("\n== %s: skipped: %s or %s absent (set ELSA_DATA) ==\n", name, pa, pb);
        return 0;
    }
    const char *paths[2] = {pa, pb};
    elsa_mesh_set *set = NULL;
    if (elsa_mesh_set_read(ctx, 2, paths, NULL, NULL, NULL, &set))
        return die(ctx, name);
    int rc = bench_set(ctx, name, set->mesh[0], set->mesh[1], bo, all_ok);
    elsa_mesh_set_free(&set);
    return rc;
}

static int bench_synth(elsa_context *ctx, const char *name, const bench_opts *bo, int *all_ok)
{
    elsa_synth_shape_options so = elsa_synth_shape_options_default();
    elsa_synth_set *set = NULL;
    int rc, ia, ib;
    if (!strcmp(name, "arm")) {
        so.vertices = 2500;
        rc = elsa_synth_arm(ctx, &so, &set);
        ia = 0; /* straight */
        ib = 2; /* arc bend */
    } else {
        so.vertices = 10242;
        so.steps = 2;
        rc = elsa_synth_bend(ctx, &so, &set);
        ia = 0;
        ib = 1;
    }
    if (rc)
        return die(ctx, name);
    elsa_mesh *A = NULL, *B = NULL;
    if (elsa_synth_set_mesh(ctx, set, ia, &A) || elsa_synth_set_mesh(ctx, set, ib, &B)) {
        elsa_mesh_free(&A);
        elsa_synth_set_free(&set);
        return die(ctx, name);
    }
    char label[64];
    snprintf(label, sizeof label, "%s", name);
    rc = bench_set(ctx, label, A, B, bo, all_ok);
    elsa_mesh_free(&A);
    elsa_mesh_free(&B);
    elsa_synth_set_free(&set);
    return rc;
}

static void split_pair(const char *text, char *a, char *b, size_t size)
{
    const char *comma = strchr(text, ',');
    if (!comma) {
        snprintf(a, size, "%s", text);
        b[0] = '\0';
        return;
    }
    snprintf(a, size, "%.*s", (int)(comma - text), text);
    snprintf(b, size, "%s", comma + 1);
}

static const char usage[] =
    "usage: bench_interp [--frames N (100)] [--key K (20)] [--csv PATH] [--sets LIST]\n"
    "         [--floor-every M (5)] [--floor-iterations I (300)] [--horse A,B] [--hand A,B]\n"
    "Sequences of N frames between two poses (sets horse, hand, arm, bend10k):\n"
    "every frame embedded, key frames every K with reconstruction in between,\n"
    "vertex interpolation, and every M frames the floor; max_rel, rms_rel, closure,\n"
    "volume, flips and time per frame (CSV) and a summary. Real sets are skipped\n"
    "when ELSA_DATA (or ../shared/data) lacks them.\n";

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    static const struct option longopts[] = {
        {"frames", required_argument, NULL, 'n'}, {"key", required_argument, NULL, 'k'},
        {"csv", required_argument, NULL, 'c'},    {"sets", required_argument, NULL, 's'},
        {"floor-every", required_argument, NULL, 'f'},
        {"floor-iterations", required_argument, NULL, 'i'},
        {"horse", required_argument, NULL, 'H'},  {"hand", required_argument, NULL, 'G'},
        {NULL, 0, NULL, 0}};
    bench_opts bo = {100, 20, 5, 300, NULL};
    const char *csv = "bench_interp.csv", *sets = "horse,hand,arm,bend10k";
    char horse_a[256] = "horse-01.obj", horse_b[256] = "horse-06.obj";
    char hand_a[256] = "0.off", hand_b[256] = "5.off";
    int c;
    opterr = 0; /* cli_getopt_error says what was wrong */
    while ((c = cli_getopt(argc, argv, "", longopts)) != -1) {
        switch (c) {
        case 'n': bo.frames = atoi(optarg); break;
        case 'k': bo.key = atoi(optarg); break;
        case 'c': csv = optarg; break;
        case 's': sets = optarg; break;
        case 'f': bo.floor_every = atoi(optarg); break;
        case 'i': bo.floor_iterations = atoi(optarg); break;
        case 'H': split_pair(optarg, horse_a, horse_b, sizeof horse_a); break;
        case 'G': split_pair(optarg, hand_a, hand_b, sizeof hand_a); break;
        default:
            if (cli_getopt_error())
                fprintf(stderr, "bench_interp: %s\n", cli_getopt_error());
            fputs(usage, stderr);
            return 1;
        }
    }
    if (bo.frames < 2 || bo.key < 1 || bo.floor_every < 1 || bo.floor_iterations < 1) {
        fprintf(stderr, "bench_interp: bad option value\n");
        return 1;
    }
    bo.csv = fopen(csv, "w");
    if (!bo.csv) {
        perror(csv);
        return 1;
    }
    fprintf(bo.csv, "set,frame,t,mode,max_rel,rms_rel,rms_rel_edge,closure_energy,volume,flips,"
                    "seconds\n");
    elsa_context *ctx = elsa_context_alloc();
    int fails = 0, all_ok = 1;
    printf("bench_interp: %d-frame sequences, key frames every %d, floor every %d frames "
           "(polish, up to %d iterations, from the vertex-interpolated mesh)\n",
           bo.frames, bo.key, bo.floor_every, bo.floor_iterations);
    if (strstr(sets, "horse"))
        fails += bench_files(ctx, "horse", "horse-poses", horse_a, horse_b, &bo, &all_ok);
    if (strstr(sets, "hand"))
        fails += bench_files(ctx, "hand", "hand-gestures", hand_a, hand_b, &bo, &all_ok);
    if (strstr(sets, "arm"))
        fails += bench_synth(ctx, "arm", &bo, &all_ok);
    if (strstr(sets, "bend10k"))
        fails += bench_synth(ctx, "bend10k", &bo, &all_ok);
    fclose(bo.csv);
    printf("\nper-frame rows in %s\n", csv);
    elsa_context_free(&ctx);
    return fails ? 1 : 0;
}
