/* bench_synth: the target "600 faces of 10k vertices in under 30 s".
 * Generates `elsa synth faces --subjects 200` (3 expressions = 600 meshes) of
 * about 10k vertices into a temporary folder, in each format, and prints the
 * time to generate the positions, the time to write, meshes/s and the total.
 * Usage: bench_synth [subjects (200)] [vertices (10000)] [formats (ply,obj,off)] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "usage.h"
#include "synth.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void rm_files(const elsa_synth_set *s, const char *dir, const char *ext)
{
    char path[4096];
    for (int32_t i = 0; i < s->n; i++) {
        if (snprintf(path, sizeof path, "%s/%s.%s", dir, s->names[i], ext) < (int)sizeof path)
            unlink(path);
    }
    if (snprintf(path, sizeof path, "%s/labels.csv", dir) < (int)sizeof path)
        unlink(path);
}

static const char usage[] =
    "usage: bench_synth [SUBJECTS (200)] [VERTICES (10000)] [FORMATS (ply,obj,off)]\n"
    "Generates SUBJECTS x 3 synthetic faces of about VERTICES vertices (elsa synth\n"
    "faces) into a temporary folder in each format; prints the time to generate\n"
    "the positions, to write them, meshes/s and the total (target: 600 faces of\n"
    "10k vertices in under 30 s).\n";

int main(int argc, char **argv)
{
    if (analysis_help(argc, argv, usage))
        return 0;
    int subjects = argc > 1 ? atoi(argv[1]) : 200, vertices = argc > 2 ? atoi(argv[2]) : 10000;
    const char *formats = argc > 3 ? argv[3] : "ply,obj,off";
    elsa_context *ctx = elsa_context_alloc();
    elsa_synth_faces_options o = elsa_synth_faces_options_default();
    o.subjects = subjects;
    o.vertices = vertices;
    double t0 = now();
    elsa_synth_set *s = NULL;
    if (!ctx || elsa_synth_faces(ctx, &o, &s)) {
        fprintf(stderr, "bench_synth: %s\n", elsa_context_message(ctx));
        return 1;
    }
    double t_setup = now() - t0;
    double *X = malloc(sizeof(double) * 3 * (size_t)s->V);
    t0 = now();
    for (int32_t i = 0; i < s->n; i++)
        elsa_synth_set_positions(ctx, s, i, X);
    double t_gen = now() - t0;
    free(X);
    printf("faces: %d meshes, V %d F %d\n", s->n, s->V, s->F);
    printf("  set up %.3f s; positions only: %.3f s (%.0f meshes/s)\n", t_setup, t_gen,
           s->n / t_gen);
    const char *tmp = getenv("TMPDIR");
    char dirbuf[4096];
    snprintf(dirbuf, sizeof dirbuf, "%s/elsa-bench-synth-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(dirbuf)) {
        perror("mkdtemp");
        return 1;
    }
    int rc = 0;
    for (int fmt = 0; fmt < 3 && !rc; fmt++) {
        const char *ext = elsa_synth_format_name(fmt);
        if (!strstr(formats, ext))
            continue;
        t0 = now();
        for (int32_t i = 0; i < s->n && !rc; i++)
            rc = elsa_synth_write_mesh(ctx, s, i, dirbuf, fmt);
        if (!rc)
            rc = elsa_synth_write_labels(ctx, s, dirbuf);
        double t = now() - t0;
        if (rc)
            fprintf(stderr, "bench_synth: %s\n", elsa_context_message(ctx));
        else
            printf("  %s: generate + write %d meshes: %.2f s total, %.1f meshes/s%s\n", ext,
                   s->n, t + t_setup, s->n / t,
                   s->n == 600 && vertices == 10000 ? (t + t_setup < 30 ? "  (target < 30 s: met)"
                                                                      : "  (target < 30 s: MISSED)")
                                                    : "");
        rm_files(s, dirbuf, ext);
    }
    rmdir(dirbuf);
    elsa_synth_set_free(&s);
    elsa_context_free(&ctx);
    return rc ? 1 : 0;
}
