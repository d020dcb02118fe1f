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

/* What read_scalars knows between lines. */
typedef struct scalar_reader {
    const char *path, *column; /* the file; --column or NULL */
    int first;                 /* no value or header line seen yet */
    int col;                   /* the index of column in the header */
    long lineno;
} scalar_reader;

enum { SCALAR_SKIP, SCALAR_VALUE };

/* One line of a scalar file, the n-th value if it is one: SCALAR_VALUE with
 * the value in *x, SCALAR_SKIP for a blank line, a comment or the header, or
 * -1 with the exit code in *code after printing the error. */
static int scalar_line(scalar_reader *r, char *line, size_t n, double *x, int *code)
{
    char *p = line;
    while (*p == ' ' || *p == '\t')
        p++;
    if (*p == '\0' || *p == '#')
        return SCALAR_SKIP;
    if (r->column && r->first) {
        r->first = 0;
        if ((r->col = header_column(p, r->column)) < 0) {
            *code = cli_error("render", CLI_INPUT, "%s: line %ld: no column '%s' in the header",
                              r->path, r->lineno, r->column);
            return -1;
        }
        return SCALAR_SKIP;
    }
    if (r->column && !(p = csv_field(p, r->col))) {
        *code = cli_error("render", CLI_INPUT, "%s: line %ld: no field %d ('%s')", r->path,
                          r->lineno, r->col + 1, r->column);
        return -1;
    }
    char *end;
    *x = strtod(p, &end);
    while (*end == ' ' || *end == '\t')
        end++;
    if (end == p || *end != '\0') {
        if (r->first) { /* a header line */
            r->first = 0;
            return SCALAR_SKIP;
        }
        p[strcspn(p, "\r\n")] = '\0';
        *code = cli_error("render", CLI_INPUT, "%s: line %ld: '%.200s' is not one number",
                          r->path, r->lineno, p);
        return -1;
    }
    r->first = 0;
    if (isinf(*x)) { /* inf, or a number too large for a double */
        p[strcspn(p, "\r\n")] = '\0';
        *code = cli_error("render", CLI_INPUT, "%s: line %ld (value %zu): '%.200s' is not "
                          "finite (nan marks a missing value; inf is refused)", r->path,
                          r->lineno, n + 1, p);
        return -1;
    }
    return SCALAR_VALUE;
}

/* v with twice its *cap entries (*cap updated), or NULL with v freed. */
static double *grow_values(double *v, size_t *cap)
{
    double *w = realloc(v, 2 * *cap * sizeof *v);
    if (!w) {
        free(v);
        return NULL;
    }
    *cap *= 2;
    return w;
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
    scalar_reader r = {.path = path, .column = column, .first = 1, .col = -1};
    size_t cap = 1024, n = 0, lcap = 0;
    double *v = malloc(cap * sizeof *v);
    char *line = NULL;
    int got, failed = 0;
    elsa_context *ctx = elsa_context_alloc();
    while (v && ctx && (got = cli_getline(ctx, f, path, &line, &lcap, &r.lineno)) != 0) {
        double x;
        if (got < 0) {
            *code = cli_fail("render", ctx);
            failed = 1;
            break;
        }
        const int kind = scalar_line(&r, line, n, &x, code);
        if (kind < 0) {
            failed = 1;
            break;
        }
        if (kind == SCALAR_SKIP)
            continue;
        if (n == cap && !(v = grow_values(v, &cap)))
            break;
        v[n++] = x;
    }
    fclose(f);
    free(line);
    if (!failed && (!v || !ctx)) {
        *code = cli_error("render", CLI_IO, "out of memory");
        failed = 1;
    }
    elsa_context_free(&ctx);
    if (failed) {
        free(v);
        return -1;
    }
    *out = v;
    return (long)n;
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
    elsa_render_options render;
    elsa_mesh_file_read_options read;
} render_args;

enum { NOT_THIS_GROUP = -2 };

/* An option of the picture and camera into a, or NOT_THIS_GROUP. */
static int parse_picture_option(int c, char *text, render_args *a)
{
    elsa_render_options *o = &a->render;
    char *end;
    switch (c) {
    case OPT_VIEW:
        if (elsa_render_view_parse(text, o->view, o->up))
            return cli_usage_error("render", "--view '%s': not front, back, left, right, "
                                   "top, bottom, iso or a nonzero x,y,z", text);
        a->view = text;
        return CLI_OK;
    case OPT_UP:
        if (elsa_render_axis_parse(text, a->up))
            return cli_usage_error("render", "--up '%s': not x, y, z, -x, -y or -z", text);
        a->have_up = 1;
        return CLI_OK;
    case OPT_SIZE:
        if (parse_size(text, &o->width, &o->height))
            return cli_usage_error("render", "--size '%s': not WxH (1..16384 each)", text);
        return CLI_OK;
    case OPT_PANEL:
        if (parse_size(text, &o->panel_width, &o->panel_height))
            return cli_usage_error("render", "--panel-size '%s': not WxH (1..16384 each)", text);
        return CLI_OK;
    case OPT_GRID:
        if (parse_size(text, &o->cols, &o->rows) || o->cols > 256 || o->rows > 256)
            return cli_usage_error("render", "--grid '%s': not CxR (1..256 each)", text);
        a->grid = 1;
        return CLI_OK;
    case OPT_CAPTIONS: a->captions = text; return CLI_OK;
    case OPT_FIT:
        if (!strcmp(text, "union"))
            o->fit = ELSA_RENDER_FIT_UNION;
        else if (!strcmp(text, "panel"))
            o->fit = ELSA_RENDER_FIT_PANEL;
        else
            return cli_usage_error("render", "--fit '%s': not union or panel", text);
        return CLI_OK;
    case OPT_WIRE: o->wireframe = 1; return CLI_OK;
    case OPT_FLAT: o->flat = 1; return CLI_OK;
    case OPT_FOV:
        o->fov_degrees = strtod(text, &end);
        if (end == text || *end || !(o->fov_degrees >= 0 && o->fov_degrees < 170))
            return cli_usage_error("render", "--fov '%s': not a number in [0, 170)", text);
        return CLI_OK;
    case OPT_SSAA:
        o->supersample = (int32_t)strtol(text, &end, 10);
        if (end == text || *end || o->supersample < 1 || o->supersample > 4)
            return cli_usage_error("render", "--ssaa '%s': not 1, 2, 3 or 4", text);
        return CLI_OK;
    default: return NOT_THIS_GROUP;
    }
}

/* An option of the colours (mesh colours, scalars, colour map) into a, or
 * NOT_THIS_GROUP. */
static int parse_colour_option(int c, const char *text, render_args *a)
{
    elsa_render_options *o = &a->render;
    float rgb[3];
    int used = 0;
    switch (c) {
    case OPT_COLOR:
        if (parse_color(text, rgb))
            return cli_usage_error("render", "--color '%s': not R,G,B in [0, 1] or #rrggbb", text);
        if (a->ncolors == MAX_ARGS)
            return cli_usage_error("render", "too many --color options");
        a->colors[a->ncolors++] = text;
        return CLI_OK;
    case OPT_COLUMN:
        if (!text[0] || strchr(text, ','))
            return cli_usage_error("render", "--column '%s': a column name", text);
        a->column = text;
        return CLI_OK;
    case OPT_SCALAR:
        if (a->nscalars == MAX_ARGS)
            return cli_usage_error("render", "too many --scalar options");
        a->scalars[a->nscalars++] = text;
        return CLI_OK;
    case OPT_PER:
        if (!strcmp(text, "vertex"))
            a->per = 1;
        else if (!strcmp(text, "face"))
            a->per = 2;
        else
            return cli_usage_error("render", "--per '%s': not vertex or face", text);
        return CLI_OK;
    case OPT_RANGE:
        if (sscanf(text, "%lf:%lf%n", &o->range_lo, &o->range_hi, &used) != 2 || text[used] ||
            !isfinite(o->range_lo) || !isfinite(o->range_hi) || !(o->range_lo < o->range_hi))
            return cli_usage_error("render", "--range '%s': not LO:HI with LO < HI", text);
        return CLI_OK;
    case OPT_CMAP:
        if (elsa_render_colormap_parse(text, &o->colormap))
            return cli_usage_error("render", "--colormap '%s': not viridis or coolwarm", text);
        return CLI_OK;
    case OPT_BAR: o->colorbar = 1; return CLI_OK;
    case OPT_LABEL: o->colorbar_label = text; return CLI_OK;
    default: return NOT_THIS_GROUP;
    }
}

/* The options into a; -1 after --help. */
static int parse(int argc, char **argv, render_args *a)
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
    int c, rc;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:tqh", longopts)) != -1) {
        switch (c) {
        case 'o': a->output = optarg; break;
        case 't': a->read.triangulate = 1; break;
        case 'q': a->quiet = 1; break;
        case 'h': fputs(render_help, stdout); return -1;
        case '?':
        case ':': return cli_unknown_option("render");
        default:
            if ((rc = parse_picture_option(c, optarg, a)) == NOT_THIS_GROUP)
                rc = parse_colour_option(c, optarg, a);
            if (rc == NOT_THIS_GROUP)
                return cli_unknown_option("render");
            if (rc)
                return rc;
        }
    }
    return CLI_OK;
}

/* The n mesh files and the options against each other and against the
 * picture written, before anything is read. */
static int check(const render_args *a, char *const *files, int n)
{
    const elsa_render_options *o = &a->render;
    if (n < 1)
        return cli_usage_error("render", "no mesh files given");
    if (!a->output)
        return cli_usage_error("render", "no output file (-o OUT.png)");
    if (!cli_has_extension(a->output, ".png"))
        return cli_usage_error("render", "output '%s' is not a .png file", a->output);
    if (!elsa_render_available())
        return cli_error("render", CLI_IO, "elsa was built without rendering (meson option "
                         "render: install libosmesa6-dev and libpng-dev, then reconfigure)");
    if (a->grid && n > o->cols * o->rows)
        return cli_usage_error("render", "grid %dx%d has %d panel%s for %d meshes", o->cols,
                               o->rows, o->cols * o->rows, o->cols * o->rows == 1 ? "" : "s", n);
    if (a->ncolors > 1 && a->ncolors != n)
        return cli_usage_error("render", "%d --color options for %d meshes (give 1 or %d)",
                               a->ncolors, n, n);
    if (a->column && !a->nscalars)
        return cli_usage_error("render", "--column needs --scalar");
    if (a->nscalars > 1 && a->nscalars != n)
        return cli_usage_error("render", "%d --scalar options for %d meshes (give 1 or %d)",
                               a->nscalars, n, n);
    if (o->colorbar && !a->nscalars)
        return cli_usage_error("render", "--colorbar needs --scalar");
    /* the meshes and scalar files against the picture */
    const char **in = malloc(sizeof *in * ((size_t)n + (size_t)a->nscalars + 1));
    if (!in)
        return cli_error("render", CLI_IO, "out of memory");
    int n_in = 0;
    for (int i = 0; i < n; i++)
        in[n_in++] = files[i];
    for (int i = 0; i < a->nscalars; i++)
        in[n_in++] = a->scalars[i];
    const int checked = cli_check_outputs("render", in, n_in, &a->output, 1);
    free(in);
    return checked;
}

/* What render_run reads: the n meshes, the --scalar values and their counts. */
typedef struct render_inputs {
    int n;
    elsa_mesh **meshes;
    double **values;
    long *counts;
} render_inputs;

/* The meshes (a step of prog each) and the scalar files into in. */
static int read_inputs(elsa_context *ctx, const render_args *a, char *const *files,
                       cli_progress *prog, render_inputs *in)
{
    int code = CLI_OK;
    for (int i = 0; i < in->n; i++) {
        if (elsa_mesh_read(ctx, files[i], &a->read, &in->meshes[i], NULL))
            return cli_fail("render", ctx);
        cli_progress_step(prog, i + 1);
    }
    for (int k = 0; k < a->nscalars; k++)
        if ((in->counts[k] = read_scalars(a->scalars[k], a->column, &in->values[k], &code)) < 0)
            return code;
    return CLI_OK;
}

/* What mesh i is drawn with: its panel, colour and scalar values (checked
 * against its vertex and face counts). */
static int make_item(const render_args *a, const render_inputs *in, char *const *files, int i,
                     elsa_render_item *it)
{
    it->mesh = in->meshes[i];
    it->panel = a->grid ? i : 0;
    if (a->ncolors)
        parse_color(a->colors[a->ncolors == 1 ? 0 : i], it->color);
    else
        elsa_render_palette(a->grid ? 0 : i, it->color);
    if (!a->nscalars)
        return CLI_OK;
    const int k = a->nscalars == 1 ? 0 : i;
    const long c = in->counts[k];
    const int32_t V = in->meshes[i]->V, F = in->meshes[i]->F;
    int per = a->per;
    if (!per)
        per = c == V ? 1 : c == F ? 2 : 0;
    if (!per || (per == 1 && c != V) || (per == 2 && c != F))
        return cli_error("render", CLI_INPUT,
                         "%s: %ld value%s, but %s has %d vertices and %d faces%s", a->scalars[k],
                         c, c == 1 ? "" : "s", files[i], V, F,
                         a->per == 1 ? " (--per vertex)" : a->per == 2 ? " (--per face)" : "");
    it->scalar = in->values[k];
    it->scalar_kind = per == 1 ? ELSA_RENDER_SCALAR_VERTEX : ELSA_RENDER_SCALAR_FACE;
    return CLI_OK;
}

/* --captions split into caps (MAX_ARGS) and set in o; without --grid the one
 * scene is one panel. */
static int set_captions(const render_args *a, char **caps, elsa_render_options *o)
{
    if (!a->captions)
        return CLI_OK;
    if (!a->grid)
        o->cols = o->rows = 1;
    o->n_captions = split_list(a->captions, caps, MAX_ARGS);
    o->captions = (const char *const *)caps;
    const int panels = o->cols * o->rows;
    if (o->n_captions > panels)
        return cli_usage_error("render", "%d captions for %d panel%s (grid %dx%d)",
                               o->n_captions, panels, panels == 1 ? "" : "s", o->cols, o->rows);
    return CLI_OK;
}

/* The camera (the view as seen by a model with its up axis up), the items,
 * then the sheet drawn and written. */
static int draw(elsa_context *ctx, const render_args *a, const render_inputs *in,
                char *const *files, cli_progress *prog, elsa_render_item *items)
{
    const int n = in->n;
    elsa_render_options o = a->render;
    double up[3] = {a->up[0], a->up[1], a->up[2]};
    if (!a->have_up)
        elsa_render_up_axis((const elsa_mesh *const *)in->meshes, n, up);
    elsa_render_view_parse_up(a->view ? a->view : "front", up, o.view, o.up);
    int code = CLI_OK;
    for (int i = 0; i < n && !code; i++)
        code = make_item(a, in, files, i, &items[i]);
    char *caps[MAX_ARGS];
    if (!code)
        code = set_captions(a, caps, &o);
    if (code)
        return code;
    cli_progress_note(prog, n, "drawing %d mesh%s", n, n == 1 ? "" : "es");
    elsa_render_image *img = NULL;
    if (elsa_render_sheet(ctx, items, n, &o, &img) || elsa_render_png_write(ctx, a->output, img))
        code = cli_fail("render", ctx);
    else {
        cli_progress_step(prog, n + 1);
        cli_progress_end(prog);
        if (!a->quiet)
            printf("wrote %s (%dx%d, %d mesh%s)\n", a->output, img->width, img->height, n,
                   n == 1 ? "" : "es");
    }
    elsa_render_image_free(&img);
    return code;
}

/* Reads the meshes and scalar files, then draws them (a step of progress
 * each and one for the drawing). */
static int render_run(const render_args *a, char *const *files, int n)
{
    int code = CLI_OK;
    const size_t ns = (size_t)(a->nscalars > 0 ? a->nscalars : 1);
    elsa_context *ctx = elsa_context_alloc();
    render_inputs in = {.n = n,
                        .meshes = calloc((size_t)n, sizeof(elsa_mesh *)),
                        .values = calloc(ns, sizeof(double *)),
                        .counts = calloc(ns, sizeof(long))};
    elsa_render_item *items = calloc((size_t)n, sizeof *items);
    if (!ctx || !in.meshes || !items || !in.values || !in.counts) {
        code = cli_error("render", CLI_IO, "out of memory");
    } else {
        cli_progress prog;
        cli_progress_start(&prog, "render", n + 1, a->quiet);
        code = read_inputs(ctx, a, files, &prog, &in);
        if (!code)
            code = draw(ctx, a, &in, files, &prog, items);
    }
    for (int i = 0; in.meshes && i < n; i++)
        elsa_mesh_free(&in.meshes[i]);
    for (int k = 0; in.values && k < a->nscalars; k++)
        free(in.values[k]);
    free(in.values);
    free(in.counts);
    free(in.meshes);
    free(items);
    elsa_context_free(&ctx);
    return code;
}

int elsa_cmd_render(int argc, char **argv)
{
    render_args a;
    memset(&a, 0, sizeof a);
    a.render = elsa_render_options_default();
    a.read = elsa_mesh_file_read_options_default();
    int code = parse(argc, argv, &a);
    if (code)
        return code < 0 ? CLI_OK : code;
    if ((code = check(&a, argv + optind, argc - optind)))
        return code;
    return render_run(&a, argv + optind, argc - optind);
}
