/* elsa render: meshes to a shaded PNG, one picture or a contact sheet. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *render_help =
    "usage: elsa render [options] MESH... -o OUT.png\n\n"
    "Draws meshes (OBJ, OFF, PLY, STL) into a PNG, offscreen (OSMesa), with depth\n"
    "testing, smooth shading (creases over 40 degrees kept) under a headlight and\n"
    "a fill light, on white, antialiased.  Without --grid all meshes share one\n"
    "scene (overlaid, in distinct colours); with --grid CxR mesh i goes to panel i\n"
    "(row-major) of a contact sheet, every panel seen by the SAME camera.\n\n"
    "options:\n"
    "  -o, --output FILE     the PNG to write (written to a temporary file, renamed)\n"
    "      --view V          front (default), back, left, right, top, bottom, iso,\n"
    "                        as seen by a model with the --up axis up (front of a\n"
    "                        y-up model looks down -z, of a z-up one along +y),\n"
    "                        or x,y,z: the direction from the meshes toward the\n"
    "                        camera, in the files' coordinates\n"
    "      --up AXIS         the meshes' up axis: x, y, z, -x, -y or -z (default:\n"
    "                        z when the meshes extend more than 1.25 times as far\n"
    "                        along z as along y, else y)\n"
    "      --size WxH        the whole image in pixels (default: 400x400 per panel\n"
    "                        plus the caption strip and colour bar)\n"
    "      --panel-size WxH  the size of one panel instead (default 400x400)\n"
    "      --grid CxR        a contact sheet of C columns and R rows\n"
    "      --captions LIST   comma-separated captions under the panels\n"
    "      --fit union|panel one camera framing all meshes (default) or each panel\n"
    "                        framed on its own\n"
    "      --color R,G,B     mesh colour, components in [0, 1] (or #rrggbb); give\n"
    "                        once for all meshes or once per mesh\n"
    "      --wireframe       draw the edges over the surface\n"
    "      --flat            flat shading (one normal per face)\n"
    "      --fov DEG         vertical field of view (default 20; 0 = orthographic)\n"
    "      --scalar FILE     values to colour by: one number per line (a header line\n"
    "                        and '#' comments are skipped), as many as the mesh has\n"
    "                        vertices or faces; once for all meshes or once per mesh.\n"
    "                        nan marks a missing value (drawn gray, left out of the\n"
    "                        default range); inf is refused (exit 2)\n"
    "      --column NAME     the --scalar files are CSV with a header: colour by the\n"
    "                        column NAME (e.g. the outside column of a --report-faces\n"
    "                        file of mean, walk, expr, embed)\n"
    "      --per vertex|face what the scalar values belong to (default: by count;\n"
    "                        vertices when V = F)\n"
    "      --range LO:HI     the colour map range (default: min and max of the values)\n"
    "      --colormap NAME   viridis (default) or coolwarm (signed values)\n"
    "      --colorbar        draw the colour bar with its range\n"
    "      --label TEXT      a title over the colour bar\n"
    "      --ssaa N          supersampling factor 1..4 (default 2)\n"
    "  -t, --triangulate     split polygons into fans\n"
    "      --progress        a line per step on stderr with the elapsed time\n"
    "                        (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet           print nothing on success, no progress\n"
    "  -h, --help            this text\n\n"
    "exit status: 0 ok, 1 usage (bad option, grid too small for the meshes), 2 bad\n"
    "input (invalid mesh, scalar count, a scalar value not a number or infinite),\n"
    "4 I/O failure (cannot read or write, or elsa built without rendering).\n";

enum {
    OPT_VIEW = 256, OPT_SIZE, OPT_PANEL, OPT_GRID, OPT_CAPTIONS, OPT_FIT, OPT_COLOR,
    OPT_WIRE, OPT_FLAT, OPT_FOV, OPT_SCALAR, OPT_PER, OPT_RANGE, OPT_CMAP, OPT_BAR,
    OPT_LABEL, OPT_SSAA, OPT_COLUMN, OPT_UP
};

/* "WxH" with both in [1, 16384]; 0 or -1. */
static int parse_size(const char *text, int32_t *w, int32_t *h)
{
    int a, b, used = 0;
    if (sscanf(text, "%dx%d%n", &a, &b, &used) != 2 || text[used] != '\0' || a < 1 || b < 1 ||
        a > 16384 || b > 16384)
        return -1;
    *w = a;
    *h = b;
    return 0;
}

static int parse_color(const char *text, float rgb[3])
{
    unsigned v;
    int used = 0;
    if (text[0] == '#') {
        if (strlen(text) != 7 || sscanf(text + 1, "%6x%n", &v, &used) != 1 || used != 6)
            return -1;
        rgb[0] = (float)((v >> 16) & 255) / 255;
        rgb[1] = (float)((v >> 8) & 255) / 255;
        rgb[2] = (float)(v & 255) / 255;
        return 0;
    }
    double c[3];
    if (sscanf(text, "%lf,%lf,%lf%n", &c[0], &c[1], &c[2], &used) != 3 || text[used] != '\0')
        return -1;
    for (int k = 0; k < 3; k++) {
        if (!(c[k] >= 0 && c[k] <= 1))
            return -1;
        rgb[k] = (float)c[k];
    }
    return 0;
}

/* The index of column name in CSV header line (-1 when absent). */
static int header_column(char *line, const char *name)
{
    line[strcspn(line, "\r\n")] = '\0';
    int k = 0;
    for (char *p = line;; k++) {
        size_t n = strcspn(p, ",");
        if (n == strlen(name) && !strncmp(p, name, n))
            return k;
        if (!p[n])
            return -1;
        p += n + 1;
    }
}

/* Field k of a CSV line (no quoting: numbers), or NULL. */
static char *csv_field(char *line, int k)
{
    char *p = line;
    for (int i = 0; i < k; i++) {
        p = strchr(p, ',');
        if (!p)
            return NULL;
        p++;
    }
    p[strcspn(p, ",")] = '\0';
    return p;
}

/* Reads one value per line (or, with column, that column of a CSV whose
 * first line names the columns) into *out (malloc); returns the count, or
 * -1 with the exit code in *code after printing the error. */
static long read_scalars(const char *path, const char *column, double **out, int *code)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        *code = cli_error("render", CLI_IO, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    size_t cap = 1024, n = 0, lcap = 0;
    double *v = malloc(cap * sizeof *v);
    char *line = NULL;
    long lineno = 0;
    int first = 1, got, col = -1;
    elsa_context *ctx = elsa_context_alloc();
    while (v && ctx && (got = cli_getline(ctx, f, path, &line, &lcap, &lineno)) != 0) {
        if (got < 0) {
            *code = cli_fail("render", ctx);
            goto fail;
        }
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '\0' || *p == '#')
            continue;
        if (column && first) {
            first = 0;
            if ((col = header_column(p, column)) < 0) {
                *code = cli_error("render", CLI_INPUT, "%s: line %ld: no column '%s' in the "
                                  "header", path, lineno, column);
                goto fail;
            }
            continue;
        }
        if (column && !(p = csv_field(p, col))) {
            *code = cli_error("render", CLI_INPUT, "%s: line %ld: no field %d ('%s')", path,
                              lineno, col + 1, column);
            goto fail;
        }
        char *end;
        double x = strtod(p, &end);
        while (*end == ' ' || *end == '\t')
            end++;
        if (end == p || *end != '\0') {
            if (first) { /* a header line */
                first = 0;
                continue;
            }
            p[strcspn(p, "\r\n")] = '\0';
            *code = cli_error("render", CLI_INPUT, "%s: line %ld: '%.200s' is not one number",
                              path, lineno, p);
            goto fail;
        }
        first = 0;
        if (isinf(x)) { /* inf, or a number too large for a double */
            p[strcspn(p, "\r\n")] = '\0';
            *code = cli_error("render", CLI_INPUT, "%s: line %ld (value %zu): '%.200s' is not "
                              "finite (nan marks a missing value; inf is refused)", path, lineno,
                              n + 1, p);
            goto fail;
        }
        if (n == cap) {
            double *w = realloc(v, 2 * cap * sizeof *v);
            if (!w) {
                free(v);
                v = NULL;
                break;
            }
            v = w;
            cap *= 2;
        }
        v[n++] = x;
    }
    fclose(f);
    free(line);
    if (!v || !ctx) {
        free(v);
        elsa_context_free(&ctx);
        *code = cli_error("render", CLI_IO, "out of memory");
        return -1;
    }
    elsa_context_free(&ctx);
    *out = v;
    return (long)n;
fail:
    free(v);
    free(line);
    elsa_context_free(&ctx);
    fclose(f);
    return -1;
}

/* Splits a comma list in place into at most max pointers; returns the count. */
static int split_list(char *text, char **parts, int max)
{
    int n = 0;
    char *p = text;
    while (n < max) {
        parts[n++] = p;
        char *comma = strchr(p, ',');
        if (!comma)
            break;
        *comma = '\0';
        p = comma + 1;
    }
    return n;
}

enum { MAX_ARGS = 1024 };

typedef struct render_args {
    const char *output;
    const char *colors[MAX_ARGS];
    int ncolors;
    const char *scalars[MAX_ARGS];
    int nscalars;
    const char *column;   /* --column: the scalar files are CSV, this column */
    int per;              /* 0 auto, 1 vertex, 2 face */
    char *captions;
    int quiet;
    int grid;
    const char *view;     /* --view or NULL (front) */
    int have_up;          /* --up given */
    double up[3];
} render_args;

static int render_run(render_args *a, elsa_render_options *o, char **files, int n,
                      elsa_read_options *ro)
{
    int code = CLI_OK;
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh **meshes = calloc((size_t)n, sizeof *meshes);
    elsa_render_item *items = calloc((size_t)n, sizeof *items);
    double **values = calloc((size_t)(a->nscalars > 0 ? a->nscalars : 1), sizeof *values);
    long *counts = calloc((size_t)(a->nscalars > 0 ? a->nscalars : 1), sizeof *counts);
    char *caps[MAX_ARGS];
    elsa_render_image *img = NULL;
    if (!ctx || !meshes || !items || !values || !counts) {
        code = cli_error("render", CLI_IO, "out of memory");
        goto done;
    }
    cli_progress prog;
    cli_progress_start(&prog, "render", n + 1, a->quiet);
    for (int i = 0; i < n; i++) {
        if (elsa_mesh_read(ctx, files[i], ro, &meshes[i], NULL)) {
            code = cli_fail("render", ctx);
            goto done;
        }
        cli_progress_step(&prog, i + 1);
    }
    for (int k = 0; k < a->nscalars; k++)
        if ((counts[k] = read_scalars(a->scalars[k], a->column, &values[k], &code)) < 0)
            goto done;
    /* the camera: the view as seen by a model with its up axis up */
    if (!a->have_up)
        elsa_render_up_axis((const elsa_mesh *const *)meshes, n, a->up);
    elsa_render_view_parse_up(a->view ? a->view : "front", a->up, o->view, o->up);
    for (int i = 0; i < n; i++) {
        elsa_render_item *it = &items[i];
        it->mesh = meshes[i];
        it->panel = a->grid ? i : 0;
        if (a->ncolors)
            parse_color(a->colors[a->ncolors == 1 ? 0 : i], it->color);
        else
            elsa_render_palette(a->grid ? 0 : i, it->color);
        if (!a->nscalars)
            continue;
        int k = a->nscalars == 1 ? 0 : i;
        long c = counts[k];
        int32_t V = meshes[i]->V, F = meshes[i]->F;
        int per = a->per;
        if (!per)
            per = c == V ? 1 : c == F ? 2 : 0;
        if (!per || (per == 1 && c != V) || (per == 2 && c != F)) {
            code = cli_error("render", CLI_INPUT,
                             "%s: %ld value%s, but %s has %d vertices and %d faces%s",
                             a->scalars[k], c, c == 1 ? "" : "s", files[i], V, F,
                             a->per == 1 ? " (--per vertex)" : a->per == 2 ? " (--per face)" : "");
            goto done;
        }
        it->scalar = values[k];
        it->scalar_kind = per == 1 ? ELSA_RENDER_SCALAR_VERTEX : ELSA_RENDER_SCALAR_FACE;
    }
    if (a->captions) {
        o->n_captions = split_list(a->captions, caps, MAX_ARGS);
        o->captions = (const char *const *)caps;
        if (o->n_captions > o->cols * o->rows) {
            code = cli_usage_error("render", "%d captions for %d panel%s (grid %dx%d)",
                                   o->n_captions, o->cols * o->rows, o->cols * o->rows == 1 ? "" : "s", o->cols, o->rows);
            goto done;
        }
    }
    cli_progress_note(&prog, n, "drawing %d mesh%s", n, n == 1 ? "" : "es");
    if (elsa_render_sheet(ctx, items, n, o, &img) ||
        elsa_render_png_write(ctx, a->output, img)) {
        code = cli_fail("render", ctx);
        goto done;
    }
    cli_progress_step(&prog, n + 1);
    cli_progress_end(&prog);
    if (!a->quiet)
        printf("wrote %s (%dx%d, %d mesh%s)\n", a->output, img->width, img->height, n,
               n == 1 ? "" : "es");
done:
    elsa_render_image_free(&img);
    for (int i = 0; meshes && i < n; i++)
        elsa_mesh_free(&meshes[i]);
    for (int k = 0; values && k < a->nscalars; k++)
        free(values[k]);
    free(values);
    free(counts);
    free(meshes);
    free(items);
    elsa_context_free(&ctx);
    return code;
}

int elsa_cmd_render(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},   {"view", required_argument, NULL, OPT_VIEW},
        {"size", required_argument, NULL, OPT_SIZE}, {"panel-size", required_argument, NULL, OPT_PANEL},
        {"grid", required_argument, NULL, OPT_GRID},
        {"captions", required_argument, NULL, OPT_CAPTIONS},
        {"fit", required_argument, NULL, OPT_FIT},   {"color", required_argument, NULL, OPT_COLOR},
        {"colour", required_argument, NULL, OPT_COLOR},
        {"wireframe", no_argument, NULL, OPT_WIRE},  {"flat", no_argument, NULL, OPT_FLAT},
        {"fov", required_argument, NULL, OPT_FOV},   {"scalar", required_argument, NULL, OPT_SCALAR},
        {"per", required_argument, NULL, OPT_PER},   {"range", required_argument, NULL, OPT_RANGE},
        {"colormap", required_argument, NULL, OPT_CMAP},
        {"colorbar", no_argument, NULL, OPT_BAR},    {"label", required_argument, NULL, OPT_LABEL},
        {"ssaa", required_argument, NULL, OPT_SSAA}, {"triangulate", no_argument, NULL, 't'},
        {"column", required_argument, NULL, OPT_COLUMN},
        {"up", required_argument, NULL, OPT_UP},
        {"quiet", no_argument, NULL, 'q'},           {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    render_args a;
    memset(&a, 0, sizeof a);
    elsa_render_options o = elsa_render_options_default();
    elsa_read_options ro = elsa_read_options_default();
    int c;
    char *end;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:tqh", longopts)) != -1) {
        switch (c) {
        case 'o': a.output = optarg; break;
        case OPT_VIEW:
            if (elsa_render_view_parse(optarg, o.view, o.up))
                return cli_usage_error("render", "--view '%s': not front, back, left, right, "
                                       "top, bottom, iso or a nonzero x,y,z", optarg);
            a.view = optarg;
            break;
        case OPT_UP:
            if (elsa_render_axis_parse(optarg, a.up))
                return cli_usage_error("render", "--up '%s': not x, y, z, -x, -y or -z", optarg);
            a.have_up = 1;
            break;
        case OPT_SIZE:
            if (parse_size(optarg, &o.width, &o.height))
                return cli_usage_error("render", "--size '%s': not WxH (1..16384 each)", optarg);
            break;
        case OPT_PANEL:
            if (parse_size(optarg, &o.panel_width, &o.panel_height))
                return cli_usage_error("render", "--panel-size '%s': not WxH (1..16384 each)",
                                       optarg);
            break;
        case OPT_GRID:
            if (parse_size(optarg, &o.cols, &o.rows) || o.cols > 256 || o.rows > 256)
                return cli_usage_error("render", "--grid '%s': not CxR (1..256 each)", optarg);
            a.grid = 1;
            break;
        case OPT_CAPTIONS: a.captions = optarg; break;
        case OPT_FIT:
            if (!strcmp(optarg, "union"))
                o.fit = ELSA_RENDER_FIT_UNION;
            else if (!strcmp(optarg, "panel"))
                o.fit = ELSA_RENDER_FIT_PANEL;
            else
                return cli_usage_error("render", "--fit '%s': not union or panel", optarg);
            break;
        case OPT_COLOR: {
            float rgb[3];
            if (parse_color(optarg, rgb))
                return cli_usage_error("render", "--color '%s': not R,G,B in [0, 1] or #rrggbb",
                                       optarg);
            if (a.ncolors == MAX_ARGS)
                return cli_usage_error("render", "too many --color options");
            a.colors[a.ncolors++] = optarg;
            break;
        }
        case OPT_WIRE: o.wireframe = 1; break;
        case OPT_FLAT: o.flat = 1; break;
        case OPT_FOV:
            o.fov_degrees = strtod(optarg, &end);
            if (end == optarg || *end || !(o.fov_degrees >= 0 && o.fov_degrees < 170))
                return cli_usage_error("render", "--fov '%s': not a number in [0, 170)", optarg);
            break;
        case OPT_COLUMN:
            if (!optarg[0] || strchr(optarg, ','))
                return cli_usage_error("render", "--column '%s': a column name", optarg);
            a.column = optarg;
            break;
        case OPT_SCALAR:
            if (a.nscalars == MAX_ARGS)
                return cli_usage_error("render", "too many --scalar options");
            a.scalars[a.nscalars++] = optarg;
            break;
        case OPT_PER:
            if (!strcmp(optarg, "vertex"))
                a.per = 1;
            else if (!strcmp(optarg, "face"))
                a.per = 2;
            else
                return cli_usage_error("render", "--per '%s': not vertex or face", optarg);
            break;
        case OPT_RANGE: {
            int used = 0;
            if (sscanf(optarg, "%lf:%lf%n", &o.range_lo, &o.range_hi, &used) != 2 ||
                optarg[used] || !isfinite(o.range_lo) || !isfinite(o.range_hi) ||
                !(o.range_lo < o.range_hi))
                return cli_usage_error("render", "--range '%s': not LO:HI with LO < HI", optarg);
            break;
        }
        case OPT_CMAP:
            if (elsa_render_colormap_parse(optarg, &o.colormap))
                return cli_usage_error("render", "--colormap '%s': not viridis or coolwarm",
                                       optarg);
            break;
        case OPT_BAR: o.colorbar = 1; break;
        case OPT_LABEL: o.colorbar_label = optarg; break;
        case OPT_SSAA:
            o.supersample = (int32_t)strtol(optarg, &end, 10);
            if (end == optarg || *end || o.supersample < 1 || o.supersample > 4)
                return cli_usage_error("render", "--ssaa '%s': not 1, 2, 3 or 4", optarg);
            break;
        case 't': ro.triangulate = 1; break;
        case 'q': a.quiet = 1; break;
        case 'h': fputs(render_help, stdout); return CLI_OK;
        default: return cli_unknown_option("render");
        }
    }
    int n = argc - optind;
    if (n < 1)
        return cli_usage_error("render", "no mesh files given");
    if (!a.output)
        return cli_usage_error("render", "no output file (-o OUT.png)");
    if (!cli_has_extension(a.output, ".png"))
        return cli_usage_error("render", "output '%s' is not a .png file", a.output);
    if (!elsa_render_available())
        return cli_error("render", CLI_IO, "elsa was built without rendering (meson option "
                         "render: install libosmesa6-dev and libpng-dev, then reconfigure)");
    if (a.grid && n > o.cols * o.rows)
        return cli_usage_error("render", "grid %dx%d has %d panel%s for %d meshes",
                               o.cols, o.rows, o.cols * o.rows, o.cols * o.rows == 1 ? "" : "s",
                               n);
    if (a.ncolors > 1 && a.ncolors != n)
        return cli_usage_error("render", "%d --color options for %d meshes (give 1 or %d)",
                               a.ncolors, n, n);
    if (a.column && !a.nscalars)
        return cli_usage_error("render", "--column needs --scalar");
    if (a.nscalars > 1 && a.nscalars != n)
        return cli_usage_error("render", "%d --scalar options for %d meshes (give 1 or %d)",
                               a.nscalars, n, n);
    if (o.colorbar && !a.nscalars)
        return cli_usage_error("render", "--colorbar needs --scalar");
    if (a.captions && !a.grid) {
        o.cols = o.rows = 1;
    }
    { /* the meshes and scalar files against the picture */
        const char **in = malloc(sizeof *in * ((size_t)n + (size_t)a.nscalars + 1));
        if (!in)
            return cli_error("render", CLI_IO, "out of memory");
        int n_in = 0;
        for (int i = 0; i < n; i++)
            in[n_in++] = argv[optind + i];
        for (int i = 0; i < a.nscalars; i++)
            in[n_in++] = a.scalars[i];
        int checked = cli_check_outputs("render", in, n_in, &a.output, 1);
        free(in);
        if (checked)
            return checked;
    }
    return render_run(&a, &o, argv + optind, n, &ro);
}
