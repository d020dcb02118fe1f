/* figutil: shared plumbing of the analysis programs (see figutil.h). */
#include "figutil.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef FIG_DATA_DIR
#define FIG_DATA_DIR "../shared/data"
#endif

int fig_init(fig *f, const char *prog, const char *about, int argc, char **argv)
{
    memset(f, 0, sizeof *f);
    f->prog = prog;
    setvbuf(stdout, NULL, _IOLBF, 0); /* progress lines as they come, also into a log */
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printf("usage: %s OUTDIR\n%s", prog, about);
            exit(0);
        }
    if (argc != 2 || !argv[1][0] || argv[1][0] == '-') {
        fprintf(stderr, "usage: %s OUTDIR  (--help: what it does)\n", prog);
        return 1;
    }
    f->dir = argv[1];
    if (mkdir(f->dir, 0777) && errno != EEXIST) {
        fprintf(stderr, "%s: cannot create %s: %s\n", prog, f->dir, strerror(errno));
        return 4;
    }
    f->ctx = elsa_context_alloc();
    if (!f->ctx) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return 4;
    }
    f->t0 = elsa_now();
    return 0;
}

int fig_done(fig *f, int code)
{
    elsa_context_free(&f->ctx);
    return code;
}

int fig_fail(fig *f, const char *what)
{
    fprintf(stderr, "%s: %s: %s\n", f->prog, what, elsa_context_message(f->ctx));
    int code = elsa_exit_code(elsa_context_status(f->ctx));
    return code ? code : 1;
}

const char *fig_path(const fig *f, char *buf, size_t size, const char *name)
{
    int n = snprintf(buf, size, "%s/%s", f->dir, name);
    if (n < 0 || (size_t)n >= size) {
        fprintf(stderr, "%s: path too long: %s/%s\n", f->prog, f->dir, name);
        exit(4);
    }
    return buf;
}

FILE *fig_open(const fig *f, const char *name)
{
    char path[4200];
    FILE *fp = fopen(fig_path(f, path, sizeof path, name), "w");
    if (!fp)
        fprintf(stderr, "%s: cannot write %s: %s\n", f->prog, path, strerror(errno));
    return fp;
}

int fig_data(char *buf, size_t size, const char *sub)
{
    const char *env = getenv("ELSA_DATA");
    snprintf(buf, size, "%s/%s", env && *env ? env : FIG_DATA_DIR, sub);
    struct stat st;
    return stat(buf, &st) == 0;
}

int fig_faces(fig *f, int ict, int subjects, char *model, size_t size, elsa_synth_set **set)
{
    *set = NULL;
    int have = fig_data(model, size, "ict-face/neutral.obj");
    fig_data(model, size, "ict-face");
    if (ict && !have)
        return -1;
    if (ict) {
        elsa_synth_ict_options io = elsa_synth_ict_options_default();
        io.model = model;
        io.subjects = subjects;
        return elsa_synth_ict(f->ctx, &io, set) ? fig_fail(f, "ict") : 0;
    }
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = subjects;
    fo.vertices = 5000;
    return elsa_synth_faces(f->ctx, &fo, set) ? fig_fail(f, "faces") : 0;
}

elsa_mesh *fig_mesh(const elsa_topology *t, const double *X)
{
    elsa_mesh *m = NULL;
    if (elsa_mesh_alloc(NULL, t->V, t->F, &m))
        return NULL;
    memcpy(m->faces, t->faces, sizeof(int32_t) * 3 * (size_t)t->F);
    memcpy(m->X, X, sizeof(double) * 3 * (size_t)t->V);
    return m;
}

int fig_sheet(fig *f, const char *name, const elsa_render_item *items, int32_t n,
              const elsa_render_options *opts, int *written)
{
    if (written)
        *written = 0;
    if (!elsa_render_available()) {
        printf("%s: elsa was built without rendering: %s skipped\n", f->prog, name);
        return ELSA_OK;
    }
    char path[4200];
    elsa_render_image *img = NULL;
    int rc = elsa_render_sheet(f->ctx, items, n, opts, &img);
    if (!rc)
        rc = elsa_render_png_write(f->ctx, fig_path(f, path, sizeof path, name), img);
    if (!rc) {
        printf("figure: %s (%d x %d)\n", path, img->width, img->height);
        if (written)
            *written = 1;
    }
    elsa_render_image_free(&img);
    return rc;
}

elsa_render_item fig_item(const elsa_mesh *m, int32_t panel, int32_t color)
{
    elsa_render_item it;
    memset(&it, 0, sizeof it);
    it.mesh = m;
    it.panel = panel;
    elsa_render_palette(color, it.color);
    return it;
}

int fig_plot(fig *f, fig_plot_fn fn, const char *csv, const char *png,
             const elsa_plot_options *opts, int *written)
{
    if (written)
        *written = 0;
    if (!elsa_plot_available()) {
        printf("%s: gnuplot not found: %s skipped\n", f->prog, png);
        return ELSA_OK;
    }
    char pc[4200], pp[4200];
    int rc = fn(f->ctx, fig_path(f, pc, sizeof pc, csv), fig_path(f, pp, sizeof pp, png), opts);
    if (!rc) {
        printf("figure: %s\n", pp);
        if (written)
            *written = 1;
    }
    return rc;
}

double fig_elapsed(const fig *f)
{
    return elsa_now() - f->t0;
}

double fig_displacement(int32_t V, const double *X, const double *Y, double *d)
{
    double mx = 0;
    for (int32_t i = 0; i < V; i++) {
        double dx = X[3 * i] - Y[3 * i], dy = X[3 * i + 1] - Y[3 * i + 1],
               dz = X[3 * i + 2] - Y[3 * i + 2];
        double v = sqrt(dx * dx + dy * dy + dz * dz);
        if (d)
            d[i] = v;
        if (v > mx)
            mx = v;
    }
    return mx;
}

double fig_diagonal(int32_t V, const double *X)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int32_t i = 0; i < V; i++)
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(lo[c], X[3 * i + c]);
            hi[c] = fmax(hi[c], X[3 * i + c]);
        }
    double s = 0;
    for (int c = 0; c < 3; c++)
        s += (hi[c] - lo[c]) * (hi[c] - lo[c]);
    return sqrt(s);
}

int fig_warm(int def, const char **name)
{
    static const char *names[4] = {"predict", "previous", "none (cold)", "anchored"};
    const char *env = getenv("FIG_WARM");
    int w = def;
    if (env && !strcmp(env, "predict"))
        w = ELSA_WARM_PREDICT;
    else if (env && !strcmp(env, "previous"))
        w = ELSA_WARM_PREVIOUS;
    else if (env && !strcmp(env, "none"))
        w = ELSA_WARM_NONE;
    else if (env && !strcmp(env, "anchored"))
        w = ELSA_WARM_ANCHORED;
    if (name)
        *name = w >= 0 && w < 4 ? names[w] : "?";
    return w;
}
