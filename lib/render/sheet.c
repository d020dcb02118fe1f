/* elsa render: meshes to shaded pictures and contact sheets, on OSMesa. */
#include "render/sheet.h"

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#ifdef ELSA_HAVE_RENDER
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <pthread.h>
#endif

elsa_render_options elsa_render_options_default(void)
{
    elsa_render_options o;
    memset(&o, 0, sizeof o);
    o.panel_width = o.panel_height = 400;
    o.cols = o.rows = 1;
    o.view[2] = 1;
    o.up[1] = 1;
    o.fov_degrees = 20;
    o.fit = ELSA_RENDER_FIT_UNION;
    o.margin = 0.05;
    o.wire_color[0] = o.wire_color[1] = o.wire_color[2] = 0.1f;
    o.supersample = 2;
    o.colormap = ELSA_RENDER_VIRIDIS;
    o.range_lo = o.range_hi = NAN;
    o.background[0] = o.background[1] = o.background[2] = 1;
    return o;
}

void elsa_render_palette(int32_t i, float rgb[3])
{
    static const float pal[8][3] = {
        {0.60f, 0.72f, 0.88f}, {0.94f, 0.50f, 0.40f}, {0.45f, 0.76f, 0.48f},
        {0.95f, 0.78f, 0.30f}, {0.70f, 0.55f, 0.85f}, {0.40f, 0.78f, 0.80f},
        {0.90f, 0.55f, 0.75f}, {0.65f, 0.65f, 0.65f}};
    const float *p = pal[(i < 0 ? 0 : i) % 8];
    rgb[0] = p[0];
    rgb[1] = p[1];
    rgb[2] = p[2];
}

int elsa_render_view_parse(const char *text, double view[3], double up[3])
{
    static const struct {
        const char *name;
        double view[3], up[3];
    } views[] = {
        {"front", {0, 0, 1}, {0, 1, 0}},   {"back", {0, 0, -1}, {0, 1, 0}},
        {"left", {-1, 0, 0}, {0, 1, 0}},   {"right", {1, 0, 0}, {0, 1, 0}},
        {"top", {0, 1, 0}, {0, 0, -1}},    {"bottom", {0, -1, 0}, {0, 0, 1}},
        {"iso", {1, 1, 1}, {0, 1, 0}},
    };
    if (!text)
        return -1;
    for (size_t i = 0; i < sizeof views / sizeof *views; i++)
        if (!strcasecmp(text, views[i].name)) {
            memcpy(view, views[i].view, sizeof views[i].view);
            memcpy(up, views[i].up, sizeof views[i].up);
            return 0;
        }
    double d[3];
    int used = 0;
    if (sscanf(text, "%lf,%lf,%lf%n", &d[0], &d[1], &d[2], &used) != 3 || text[used] != '\0')
        return -1;
    double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(n > 0) || !isfinite(n))
        return -1;
    memcpy(view, d, sizeof d);
    /* y up unless looking along y, then -z (as for top) or +z */
    double up_y[3] = {0, 1, 0}, up_z[3] = {0, 0, d[1] > 0 ? -1 : 1};
    memcpy(up, fabs(d[1]) > 0.99 * n ? up_z : up_y, sizeof up_y);
    return 0;
}

int elsa_render_axis_parse(const char *text, double axis[3])
{
    if (!text)
        return -1;
    double sign = 1;
    if (*text == '-' || *text == '+')
        sign = *text++ == '-' ? -1 : 1;
    int k = !strcasecmp(text, "x") ? 0 : !strcasecmp(text, "y") ? 1 : !strcasecmp(text, "z") ? 2 : -1;
    if (k < 0)
        return -1;
    axis[0] = axis[1] = axis[2] = 0;
    axis[k] = sign;
    return 0;
}

void elsa_render_up_axis(const elsa_mesh *const *meshes, int32_t n, double axis[3])
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int32_t i = 0; i < n; i++)
        for (int32_t p = 0; meshes && meshes[i] && p < meshes[i]->V; p++)
            for (int k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], meshes[i]->X[3 * p + k]);
                hi[k] = fmax(hi[k], meshes[i]->X[3 * p + k]);
            }
    axis[0] = axis[1] = axis[2] = 0;
    if (lo[1] <= hi[1] && hi[2] - lo[2] > 1.25 * (hi[1] - lo[1]))
        axis[2] = 1;
    else
        axis[1] = 1;
}

/* R e for the rotation R taking +y to axis: the columns of R are the
 * images of x, y and z (z to the front of the turned model). */
static int turn_frame(const double axis[3], double R[3][3])
{
    int k = -1;
    for (int j = 0; j < 3; j++)
        if (fabs(axis[j]) == 1 && axis[(j + 1) % 3] == 0 && axis[(j + 2) % 3] == 0)
            k = j;
    if (k < 0)
        return -1;
    const double sgn = axis[k];
    double y[3] = {0, 0, 0}, z[3] = {0, 0, 0};
    y[k] = sgn;
    if (k == 2)
        z[1] = -sgn; /* z-up: the front looks along +y, the camera at -y */
    else
        z[2] = 1;
    double x[3] = {y[1] * z[2] - y[2] * z[1], y[2] * z[0] - y[0] * z[2],
                   y[0] * z[1] - y[1] * z[0]};
    for (int r = 0; r < 3; r++) {
        R[r][0] = x[r];
        R[r][1] = y[r];
        R[r][2] = z[r];
    }
    return 0;
}

int elsa_render_view_parse_up(const char *text, const double axis[3], double view[3],
                              double up[3])
{
    double R[3][3], v[3], u[3];
    if (!axis || turn_frame(axis, R) || elsa_render_view_parse(text, v, u))
        return -1;
    double d[3];
    int used = 0;
    if (sscanf(text, "%lf,%lf,%lf%n", &d[0], &d[1], &d[2], &used) == 3 && !text[used]) {
        /* a world direction: axis up unless it looks along it */
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        double along = (d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2]) / n;
        memcpy(view, d, sizeof d);
        if (fabs(along) <= 0.99) {
            memcpy(up, axis, 3 * sizeof *up);
        } else { /* as elsa_render_view_parse does for y: the turned -z or +z */
            for (int r = 0; r < 3; r++)
                up[r] = (along > 0 ? -1 : 1) * R[r][2];
        }
        return 0;
    }
    for (int r = 0; r < 3; r++) {
        view[r] = R[r][0] * v[0] + R[r][1] * v[1] + R[r][2] * v[2];
        up[r] = R[r][0] * u[0] + R[r][1] * u[1] + R[r][2] * u[2];
    }
    return 0;
}

int elsa_render_mesh(elsa_context *ctx, const elsa_mesh *m, const elsa_render_options *opts,
                     elsa_render_image **out)
{
    elsa_render_item item;
    memset(&item, 0, sizeof item);
    item.mesh = m;
    elsa_render_palette(0, item.color);
    elsa_render_options o = opts ? *opts : elsa_render_options_default();
    o.cols = o.rows = 1;
    return elsa_render_sheet(ctx, &item, 1, &o, out);
}

/* ---- checks, layout and camera (no OpenGL) ------------------------------ */

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int normalize3(double a[3])
{
    double n = sqrt(dot3(a, a));
    if (!(n > 0) || !isfinite(n))
        return -1;
    a[0] /= n;
    a[1] /= n;
    a[2] /= n;
    return 0;
}

static int check_input(elsa_context *ctx, const elsa_render_item *items, int32_t n,
                       const elsa_render_options *o)
{
    if (!items || n < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "nothing to render");
    if (o->cols < 1 || o->rows < 1 || o->cols > 256 || o->rows > 256)
        return elsa_error(ctx, ELSA_EUSAGE, "grid %dx%d outside 1x1 .. 256x256", o->cols,
                          o->rows);
    if (o->supersample < 1 || o->supersample > 4)
        return elsa_error(ctx, ELSA_EUSAGE, "supersample %d outside 1 .. 4", o->supersample);
    if (o->width < 0 || o->height < 0 || (o->width == 0) != (o->height == 0))
        return elsa_error(ctx, ELSA_EUSAGE, "image size %dx%d: give both sides or neither",
                          o->width, o->height);
    if (!o->width && (o->panel_width < 16 || o->panel_height < 16 ||
                      o->panel_width > 16384 || o->panel_height > 16384))
        return elsa_error(ctx, ELSA_EUSAGE, "panel size %dx%d outside 16x16 .. 16384x16384",
                          o->panel_width, o->panel_height);
    if (!(o->fov_degrees >= 0 && o->fov_degrees < 170))
        return elsa_error(ctx, ELSA_EUSAGE, "field of view %g outside [0, 170) degrees",
                          o->fov_degrees);
    if (!(o->margin >= 0 && o->margin < 0.45))
        return elsa_error(ctx, ELSA_EUSAGE, "margin %g outside [0, 0.45)", o->margin);
    double v[3] = {o->view[0], o->view[1], o->view[2]};
    if (normalize3(v))
        return elsa_error(ctx, ELSA_EUSAGE, "view direction is zero or not finite");
    int32_t panels = o->cols * o->rows;
    if (o->n_captions > panels || o->n_captions < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "%d captions for a %dx%d grid of %d panels",
                          o->n_captions, o->cols, o->rows, panels);
    if (!isnan(o->range_lo) || !isnan(o->range_hi)) {
        if (!isfinite(o->range_lo) || !isfinite(o->range_hi) || !(o->range_lo < o->range_hi))
            return elsa_error(ctx, ELSA_EUSAGE, "colour range %g:%g is not lo < hi",
                              o->range_lo, o->range_hi);
    }
    int any_scalar = 0;
    for (int32_t i = 0; i < n; i++) {
        const elsa_render_item *it = &items[i];
        if (!it->mesh)
            return elsa_error(ctx, ELSA_EUSAGE, "mesh %d: NULL", i);
        if (it->panel < 0 || it->panel >= panels)
            return elsa_error(ctx, ELSA_EUSAGE,
                              "mesh %d: panel %d outside the %dx%d grid (%d panels)", i,
                              it->panel, o->cols, o->rows, panels);
        int rc = elsa_mesh_check(ctx, it->mesh);
        if (rc)
            return elsa_error_prefix(ctx, "mesh %d: ", i);
        if (it->mesh->F < 1)
            return elsa_error(ctx, ELSA_EINPUT, "mesh %d: no faces", i);
        if (it->scalar) {
            if (it->scalar_kind != ELSA_RENDER_SCALAR_VERTEX &&
                it->scalar_kind != ELSA_RENDER_SCALAR_FACE)
                return elsa_error(ctx, ELSA_EINPUT, "mesh %d: scalar without a kind "
                                  "(per vertex or per face)", i);
            any_scalar = 1;
        }
    }
    if (o->colorbar && !any_scalar)
        return elsa_error(ctx, ELSA_EUSAGE, "a colour bar needs scalar values");
    return ELSA_OK;
}

/* The colour range: the options' or the finite min and max of the scalars. */
static void scalar_range(const elsa_render_item *items, int32_t n, const elsa_render_options *o,
                         double *lo, double *hi)
{
    if (isfinite(o->range_lo) && isfinite(o->range_hi)) {
        *lo = o->range_lo;
        *hi = o->range_hi;
        return;
    }
    double a = INFINITY, b = -INFINITY;
    for (int32_t i = 0; i < n; i++) {
        if (!items[i].scalar)
            continue;
        int32_t m = items[i].scalar_kind == ELSA_RENDER_SCALAR_VERTEX ? items[i].mesh->V
                                                                     : items[i].mesh->F;
        for (int32_t k = 0; k < m; k++)
            if (isfinite(items[i].scalar[k])) {
                a = fmin(a, items[i].scalar[k]);
                b = fmax(b, items[i].scalar[k]);
            }
    }
    if (!(a <= b)) {
        a = 0;
        b = 1;
    } else if (o->colormap == ELSA_RENDER_COOLWARM && a < 0 && b > 0) {
        b = fmax(-a, b); /* diverging: zero in the middle */
        a = -b;
    } else if (a == b) {
        double d = a == 0 ? 1 : 0.5 * fabs(a);
        a -= d;
        b += d;
    }
    *lo = a;
    *hi = b;
}

/* How a caption fits a width of w pixels: on one line at font scale s;
 * else wrapped at a space or after '_', '-', ',', '/' or '.' into two lines
 * that each fit; else the same one scale smaller; else (a single word too
 * long even so) elided in its middle ("tr_reg..000" keeps both ends).
 * Never cut at the end.  The lines go into out (joined by '\n'), the scale
 * into *scale; returns the number of lines. */
static int32_t caption_fit(const char *text, int32_t w, int32_t s, char *out, size_t size,
                           int32_t *scale)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", text);
    for (char *p = buf; *p; p++)
        if (*p == '\n')
            *p = ' ';
    const int32_t n = (int32_t)strlen(buf);
    for (int32_t sc = s; sc >= 1 && sc >= s - 1; sc--) {
        *scale = sc;
        if (elsa_render_text_width(sc, buf) <= w) {
            snprintf(out, size, "%s", buf);
            return 1;
        }
        /* two lines: the break nearest the middle whose halves both fit */
        int32_t best = -1;
        for (int32_t k = 1; k < n; k++) {
            const char c = buf[k - 1];
            if (c != ' ' && c != '_' && c != '-' && c != ',' && c != '/' && c != '.')
                continue;
            int32_t a = k - (c == ' '), b = n - k; /* a space ends no line */
            if ((a * 6 - 1) * sc > w || (b * 6 - 1) * sc > w)
                continue;
            if (best < 0 || abs(2 * k - n) < abs(2 * best - n))
                best = k;
        }
        if (best > 0) {
            const int32_t a = best - (buf[best - 1] == ' ');
            snprintf(out, size, "%.*s\n%s", (int)a, buf, buf + best);
            return 2;
        }
    }
    const int32_t sc = s > 1 ? s - 1 : 1;
    int32_t fit = (w / sc + 1) / 6; /* characters that fit */
    *scale = sc;
    if (fit >= n || fit < 4) {
        snprintf(out, size, "%.*s", (int)(fit > 0 ? fit : 0), buf);
        return 1;
    }
    const int32_t head = (fit - 2) / 2, tail = fit - 2 - head;
    snprintf(out, size, "%.*s..%s", (int)head, buf, buf + n - tail);
    return 1;
}

typedef struct layout {
    int32_t W, H;           /* image */
    int32_t pw, ph;         /* panel */
    int32_t x0, y0;         /* top-left of the grid */
    int32_t cap_h;          /* caption strip under each row (0: none) */
    int32_t bar_w;          /* colour-bar strip at the right (0: none) */
    int32_t s;              /* font scale */
    char labels[3][32];     /* colour bar: hi, mid, lo */
} layout;

static int make_layout(elsa_context *ctx, const elsa_render_options *o, double lo, double hi,
                       layout *L)
{
    memset(L, 0, sizeof *L);
    int32_t ph_guess = o->width ? o->height / o->rows : o->panel_height;
    L->s = ph_guess >= 700 ? 3 : ph_guess >= 280 ? 2 : 1;
    int32_t s = L->s;
    if (o->colorbar) {
        snprintf(L->labels[0], sizeof L->labels[0], "%.3g", hi);
        snprintf(L->labels[1], sizeof L->labels[1], "%.3g", 0.5 * (lo + hi));
        snprintf(L->labels[2], sizeof L->labels[2], "%.3g", lo);
        int32_t tw = 0;
        for (int k = 0; k < 3; k++) {
            int32_t w = elsa_render_text_width(s, L->labels[k]);
            tw = w > tw ? w : tw;
        }
        L->bar_w = 8 * s + 12 * s + 6 * s + tw + 8 * s;
        if (o->colorbar_label) {
            int32_t w = elsa_render_text_width(s, o->colorbar_label) + 8 * s;
            L->bar_w = w > L->bar_w ? w : L->bar_w;
        }
    }
    L->pw = o->width ? (o->width - L->bar_w) / o->cols : o->panel_width;
    /* the caption strip: as tall as the tallest caption needs */
    for (int32_t i = 0; i < o->n_captions; i++) {
        if (!o->captions || !o->captions[i] || !o->captions[i][0])
            continue;
        char lines[300];
        int32_t sc = s, n = caption_fit(o->captions[i], L->pw - 2 * s, s, lines, sizeof lines, &sc);
        int32_t h = 7 * s + n * 9 * sc;
        L->cap_h = h > L->cap_h ? h : L->cap_h;
        L->cap_h = 16 * s > L->cap_h ? 16 * s : L->cap_h;
    }
    if (o->width) {
        L->W = o->width;
        L->H = o->height;
        L->ph = (L->H - o->rows * L->cap_h) / o->rows;
    } else {
        L->ph = o->panel_height;
        L->W = o->cols * L->pw + L->bar_w;
        L->H = o->rows * (L->ph + L->cap_h);
    }
    if (L->pw < 16 || L->ph < 16)
        return elsa_error(ctx, ELSA_EUSAGE,
                          "image %dx%d too small for a %dx%d grid%s%s: panels would be %dx%d "
                          "(at least 16x16)", L->W, L->H, o->cols, o->rows,
                          L->cap_h ? " with captions" : "", L->bar_w ? " and a colour bar" : "",
                          L->pw, L->ph);
    if (L->W > 16384 || L->H > 16384 || (double)L->pw * o->supersample > 16384 ||
        (double)L->ph * o->supersample > 16384)
        return elsa_error(ctx, ELSA_EUSAGE, "image %dx%d too large (at most 16384 a side, "
                          "and a supersampled panel too)", L->W, L->H);
    L->x0 = (L->W - L->bar_w - o->cols * L->pw) / 2;
    L->y0 = (L->H - o->rows * (L->ph + L->cap_h)) / 2;
    return ELSA_OK;
}

static void to_rgb8(const float c[3], uint8_t out[3])
{
    for (int k = 0; k < 3; k++) {
        float v = c[k] < 0 ? 0 : c[k] > 1 ? 1 : c[k];
        out[k] = (uint8_t)lrintf(255 * v);
    }
}

/* A caption fitted to the panel's width (caption_fit), each line centred
 * under the panel. */
static void draw_caption(elsa_render_image *img, const layout *L, int32_t x, int32_t y,
                         const char *text)
{
    static const uint8_t ink[3] = {20, 20, 20};
    char lines[300];
    int32_t sc = L->s;
    caption_fit(text, L->pw - 2 * L->s, L->s, lines, sizeof lines, &sc);
    int32_t ly = y + 3 * L->s;
    for (char *line = lines; line;) {
        char *nl = strchr(line, '\n');
        if (nl)
            *nl = '\0';
        int32_t tw = elsa_render_text_width(sc, line);
        elsa_render_text(img, x + (L->pw - tw) / 2, ly, sc, ink, line);
        ly += 9 * sc;
        line = nl ? nl + 1 : NULL;
    }
}

static void draw_colorbar(elsa_render_image *img, const layout *L, const elsa_render_options *o)
{
    static const uint8_t ink[3] = {20, 20, 20}, frame[3] = {90, 90, 90};
    int32_t s = L->s, sx = L->W - L->bar_w;
    int32_t top = L->H / 8 + (o->colorbar_label ? 10 * s : 0), bottom = L->H - L->H / 8;
    if (bottom - top < 8 * s) {
        top = 5 * s;
        bottom = L->H - 5 * s;
    }
    int32_t bx = sx + 8 * s, bw = 12 * s;
    for (int32_t y = top; y < bottom; y++) {
        float c[3];
        uint8_t rgb[3];
        elsa_render_colormap_eval(o->colormap, (double)(bottom - 1 - y) / (bottom - 1 - top), c);
        to_rgb8(c, rgb);
        elsa_render_image_fill(img, bx, y, bw, 1, rgb);
    }
    elsa_render_image_fill(img, bx - 1, top - 1, bw + 2, 1, frame);
    elsa_render_image_fill(img, bx - 1, bottom, bw + 2, 1, frame);
    elsa_render_image_fill(img, bx - 1, top - 1, 1, bottom - top + 2, frame);
    elsa_render_image_fill(img, bx + bw, top - 1, 1, bottom - top + 2, frame);
    int32_t ys[3] = {top, (top + bottom - 1) / 2, bottom - 1};
    for (int k = 0; k < 3; k++) {
        elsa_render_image_fill(img, bx + bw, ys[k], 3 * s, s > 1 ? s / 2 + 1 : 1, frame);
        elsa_render_text(img, bx + bw + 5 * s, ys[k] - 7 * s / 2, s, ink, L->labels[k]);
    }
    if (o->colorbar_label) {
        int32_t tw = elsa_render_text_width(s, o->colorbar_label);
        int32_t x = sx + (L->bar_w - tw) / 2;
        elsa_render_text(img, x < sx ? sx : x, top - 16 * s, s, ink, o->colorbar_label);
    }
}

typedef struct camera {
    double c[3], u[3], v[3], w[3];  /* target; right, up, toward the camera */
    double D;                       /* distance from the target to the eye */
    double znear, zfar;
    double half_w, half_h;          /* of the frustum at znear, or the ortho box */
    int ortho;
} camera;

static void camera_basis(const elsa_render_options *o, camera *cam)
{
    double w[3] = {o->view[0], o->view[1], o->view[2]}, up[3] = {o->up[0], o->up[1], o->up[2]};
    normalize3(w);
    double u[3];
    cross3(up, w, u);
    if (normalize3(u) || fabs(dot3(up, w)) > 0.999 * sqrt(dot3(up, up))) {
        double alt[3] = {0, 0, 0};
        alt[fabs(w[1]) < 0.9 ? 1 : 2] = 1;
        cross3(alt, w, u);
        normalize3(u);
    }
    double v[3];
    cross3(w, u, v);
    memcpy(cam->u, u, sizeof u);
    memcpy(cam->v, v, sizeof v);
    memcpy(cam->w, w, sizeof w);
    cam->ortho = o->fov_degrees == 0;
}

/* Frames the items of one panel (panel >= 0) or of all panels (-1). */
static void camera_fit(camera *cam, const elsa_render_item *items, int32_t n, int32_t panel,
                       const elsa_render_options *o, double aspect)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int32_t i = 0; i < n; i++) {
        if (panel >= 0 && items[i].panel != panel)
            continue;
        const elsa_mesh *m = items[i].mesh;
        for (int32_t p = 0; p < m->V; p++)
            for (int k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], m->X[3 * p + k]);
                hi[k] = fmax(hi[k], m->X[3 * p + k]);
            }
    }
    if (!(lo[0] <= hi[0]))
        for (int k = 0; k < 3; k++)
            lo[k] = hi[k] = 0;
    double extent = 0;
    for (int k = 0; k < 3; k++) {
        cam->c[k] = 0.5 * (lo[k] + hi[k]);
        extent = fmax(extent, hi[k] - lo[k]);
    }
    if (!(extent > 0))
        extent = 1;
    /* centre on the middle of the view-plane extents (the box centre can lie
     * off-centre in the picture for oblique views) */
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    for (int32_t i = 0; i < n; i++) {
        if (panel >= 0 && items[i].panel != panel)
            continue;
        const elsa_mesh *m = items[i].mesh;
        for (int32_t p = 0; p < m->V; p++) {
            double d[3] = {m->X[3 * p] - cam->c[0], m->X[3 * p + 1] - cam->c[1],
                           m->X[3 * p + 2] - cam->c[2]};
            double x = dot3(d, cam->u), y = dot3(d, cam->v);
            xlo = fmin(xlo, x);
            xhi = fmax(xhi, x);
            ylo = fmin(ylo, y);
            yhi = fmax(yhi, y);
        }
    }
    if (xlo <= xhi)
        for (int k = 0; k < 3; k++)
            cam->c[k] += 0.5 * (xlo + xhi) * cam->u[k] + 0.5 * (ylo + yhi) * cam->v[k];
    double shrink = 1 - 2 * o->margin;
    double ty = tan(0.5 * o->fov_degrees * M_PI / 180), tx = ty * aspect;
    double D = 0, zmin = INFINITY, zmax = -INFINITY, xm = 0, ym = 0;
    for (int32_t i = 0; i < n; i++) {
        if (panel >= 0 && items[i].panel != panel)
            continue;
        const elsa_mesh *m = items[i].mesh;
        for (int32_t p = 0; p < m->V; p++) {
            double d[3] = {m->X[3 * p] - cam->c[0], m->X[3 * p + 1] - cam->c[1],
                           m->X[3 * p + 2] - cam->c[2]};
            double x = fabs(dot3(d, cam->u)), y = fabs(dot3(d, cam->v)), z = dot3(d, cam->w);
            zmin = fmin(zmin, z);
            zmax = fmax(zmax, z);
            xm = fmax(xm, x);
            ym = fmax(ym, y);
            if (!cam->ortho)
                D = fmax(D, z + fmax(x / (tx * shrink), y / (ty * shrink)));
        }
    }
    if (!(zmin <= zmax))
        zmin = zmax = 0;
    double pad = 0.02 * extent;
    if (cam->ortho) {
        cam->half_h = fmax(ym, xm / aspect) / shrink;
        if (!(cam->half_h > 0))
            cam->half_h = 0.5 * extent;
        cam->half_w = cam->half_h * aspect;
        cam->D = zmax + extent;
        cam->znear = cam->D - zmax - pad;
        cam->zfar = cam->D - zmin + pad;
    } else {
        if (!(D > zmax + 1e-9 * extent))
            D = zmax + extent;
        cam->D = D;
        cam->zfar = D - zmin + pad;
        cam->znear = fmax(D - zmax - pad, 1e-3 * cam->zfar);
        cam->half_h = cam->znear * ty;
        cam->half_w = cam->half_h * aspect;
    }
}

#ifndef ELSA_HAVE_RENDER

int elsa_render_sheet(elsa_context *ctx, const elsa_render_item *items, int32_t n,
                      const elsa_render_options *opts, elsa_render_image **out)
{
    (void)items;
    (void)n;
    (void)opts;
    (void)out;
    (void)camera_fit;
    (void)camera_basis;
    (void)draw_colorbar;
    (void)draw_caption;
    (void)make_layout;
    (void)scalar_range;
    (void)check_input;
    return elsa_error(ctx, ELSA_EIO, "elsa was built without rendering (meson option render: "
                      "needs libosmesa6-dev and libpng-dev)");
}

#else

static pthread_mutex_t render_lock = PTHREAD_MUTEX_INITIALIZER;

/* Vertex arrays of one item: 3 corners per face, positions, normals, colours;
 * and the edges as GL_LINES indices into the positions of the mesh. */
typedef struct item_arrays {
    float *pos, *nrm, *col;  /* 9F each */
    float *vpos;             /* 3V (wireframe) */
    GLuint *lines;           /* 6F */
    double mean_edge;        /* mean edge length (wireframe opacity) */
} item_arrays;

static void item_arrays_free(item_arrays *a)
{
    elsa_free(a->pos);
    elsa_free(a->nrm);
    elsa_free(a->col);
    elsa_free(a->vpos);
    elsa_free(a->lines);
    memset(a, 0, sizeof *a);
}

static int item_arrays_build(elsa_context *ctx, const elsa_render_item *it,
                             const elsa_render_options *o, double lo, double hi, item_arrays *a)
{
    const elsa_mesh *m = it->mesh;
    int32_t V = m->V, F = m->F;
    memset(a, 0, sizeof *a);
    double *fn = elsa_malloc(ctx, (size_t)F, 3 * sizeof(double));
    int32_t *start = elsa_malloc(ctx, (size_t)V + 1, sizeof(int32_t));
    int32_t *vf = elsa_malloc(ctx, (size_t)F, 3 * sizeof(int32_t));
    a->pos = elsa_malloc(ctx, (size_t)F, 9 * sizeof(float));
    a->nrm = elsa_malloc(ctx, (size_t)F, 9 * sizeof(float));
    a->col = elsa_malloc(ctx, (size_t)F, 9 * sizeof(float));
    if (o->wireframe) {
        a->vpos = elsa_malloc(ctx, (size_t)V, 3 * sizeof(float));
        a->lines = elsa_malloc(ctx, (size_t)F, 6 * sizeof(GLuint));
    }
    if (!fn || !start || !vf || !a->pos || !a->nrm || !a->col ||
        (o->wireframe && (!a->vpos || !a->lines))) {
        elsa_free(fn);
        elsa_free(start);
        elsa_free(vf);
        item_arrays_free(a);
        return ELSA_ENOMEM;
    }
    /* face normals, area-weighted (|cross| = 2 area) */
    for (int32_t f = 0; f < F; f++) {
        const double *p = m->X + 3 * m->faces[3 * f], *q = m->X + 3 * m->faces[3 * f + 1],
                     *r = m->X + 3 * m->faces[3 * f + 2];
        double e1[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
        double e2[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
        cross3(e1, e2, fn + 3 * f);
    }
    /* faces around each vertex (CSR) */
    for (int32_t k = 0; k < 3 * F; k++)
        start[m->faces[k] + 1]++;
    for (int32_t v = 0; v < V; v++)
        start[v + 1] += start[v];
    for (int32_t k = 0; k < 3 * F; k++)
        vf[start[m->faces[k]]++] = k / 3;
    for (int32_t v = V; v > 0; v--)
        start[v] = start[v - 1];
    start[0] = 0;
    const double crease = cos(40 * M_PI / 180);
    for (int32_t f = 0; f < F; f++) {
        double nf[3] = {fn[3 * f], fn[3 * f + 1], fn[3 * f + 2]};
        int degenerate = normalize3(nf) != 0;
        float face_rgb[3] = {it->color[0], it->color[1], it->color[2]};
        if (it->scalar && it->scalar_kind == ELSA_RENDER_SCALAR_FACE)
            elsa_render_colormap_eval(o->colormap, (it->scalar[f] - lo) / (hi - lo), face_rgb);
        for (int k = 0; k < 3; k++) {
            int32_t v = m->faces[3 * f + k];
            double n[3] = {nf[0], nf[1], nf[2]};
            if (!o->flat && !degenerate) {
                double sum[3] = {0, 0, 0};
                for (int32_t j = start[v]; j < start[v + 1]; j++) {
                    const double *g = fn + 3 * vf[j];
                    double gn[3] = {g[0], g[1], g[2]};
                    if (normalize3(gn) == 0 && dot3(gn, nf) >= crease)
                        for (int c = 0; c < 3; c++)
                            sum[c] += g[c];
                }
                if (normalize3(sum) == 0)
                    memcpy(n, sum, sizeof sum);
            }
            float rgb[3] = {face_rgb[0], face_rgb[1], face_rgb[2]};
            if (it->scalar && it->scalar_kind == ELSA_RENDER_SCALAR_VERTEX)
                elsa_render_colormap_eval(o->colormap, (it->scalar[v] - lo) / (hi - lo), rgb);
            for (int c = 0; c < 3; c++) {
                a->pos[9 * f + 3 * k + c] = (float)m->X[3 * v + c];
                a->nrm[9 * f + 3 * k + c] = (float)n[c];
                a->col[9 * f + 3 * k + c] = rgb[c] < 0 ? 0 : rgb[c] > 1 ? 1 : rgb[c];
            }
        }
        if (o->wireframe)
            for (int k = 0; k < 3; k++) {
                a->lines[6 * f + 2 * k] = (GLuint)m->faces[3 * f + k];
                a->lines[6 * f + 2 * k + 1] = (GLuint)m->faces[3 * f + (k + 1) % 3];
            }
    }
    if (o->wireframe) {
        for (int32_t i = 0; i < 3 * V; i++)
            a->vpos[i] = (float)m->X[i];
        double sum = 0;
        for (int32_t k = 0; k < 3 * F; k++) {
            const double *p = m->X + 3 * m->faces[k], *q = m->X + 3 * m->faces[k / 3 * 3 + (k + 1) % 3];
            sum += sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                        (p[2] - q[2]) * (p[2] - q[2]));
        }
        a->mean_edge = sum / (3.0 * F);
    }
    elsa_free(fn);
    elsa_free(start);
    elsa_free(vf);
    return ELSA_OK;
}

static void gl_setup(const elsa_render_options *o)
{
    glClearColor(o->background[0], o->background[1], o->background[2], 1);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_LIGHTING);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SEPARATE_SPECULAR_COLOR);
    const GLfloat ambient[4] = {0.18f, 0.18f, 0.18f, 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    /* eye-space directions: a headlight above-left of the camera, a fill light */
    const GLfloat key_dir[4] = {-0.35f, 0.45f, 0.82f, 0}, fill_dir[4] = {0.55f, -0.30f, 0.45f, 0};
    const GLfloat key_diffuse[4] = {0.78f, 0.78f, 0.78f, 1}, key_spec[4] = {0.25f, 0.25f, 0.25f, 1};
    const GLfloat fill_diffuse[4] = {0.28f, 0.28f, 0.30f, 1}, none[4] = {0, 0, 0, 1};
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, key_dir);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, key_spec);
    glLightfv(GL_LIGHT0, GL_AMBIENT, none);
    glEnable(GL_LIGHT1);
    glLightfv(GL_LIGHT1, GL_POSITION, fill_dir);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
    glLightfv(GL_LIGHT1, GL_SPECULAR, none);
    glLightfv(GL_LIGHT1, GL_AMBIENT, none);
    const GLfloat spec[4] = {0.5f, 0.5f, 0.5f, 1};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, spec);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 40);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    glEnable(GL_NORMALIZE);
    glHint(GL_LINE_SMOOTH_HINT, GL_NICEST);
}

static void gl_camera(const camera *cam)
{
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    if (cam->ortho)
        glOrtho(-cam->half_w, cam->half_w, -cam->half_h, cam->half_h, cam->znear, cam->zfar);
    else
        glFrustum(-cam->half_w, cam->half_w, -cam->half_h, cam->half_h, cam->znear, cam->zfar);
    double eye[3];
    for (int k = 0; k < 3; k++)
        eye[k] = cam->c[k] + cam->D * cam->w[k];
    GLdouble mv[16] = {cam->u[0], cam->v[0], cam->w[0], 0, cam->u[1], cam->v[1], cam->w[1], 0,
                       cam->u[2], cam->v[2], cam->w[2], 0, -dot3(cam->u, eye),
                       -dot3(cam->v, eye), -dot3(cam->w, eye), 1};
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(mv);
}

/* Draws one item; px_per_unit: final-image pixels per scene unit at the
 * target (sets the wireframe opacity: dense meshes get faint lines). */
static void gl_draw(const item_arrays *a, int32_t F, const elsa_render_options *o,
                    double px_per_unit)
{
    glEnable(GL_LIGHTING);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1, 1);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, a->pos);
    glNormalPointer(GL_FLOAT, 0, a->nrm);
    glColorPointer(3, GL_FLOAT, 0, a->col);
    glDrawArrays(GL_TRIANGLES, 0, 3 * F);
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisable(GL_POLYGON_OFFSET_FILL);
    if (o->wireframe) {
        glDisable(GL_LIGHTING);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        glLineWidth((GLfloat)o->supersample);
        double edge_px = a->mean_edge * px_per_unit;
        double alpha = fmin(0.75, fmax(0.06, 0.06 * edge_px - 0.08));
        glColor4f(o->wire_color[0], o->wire_color[1], o->wire_color[2], (GLfloat)alpha);
        glVertexPointer(3, GL_FLOAT, 0, a->vpos);
        glDrawElements(GL_LINES, 6 * F, GL_UNSIGNED_INT, a->lines);
        glDepthMask(GL_TRUE);
        glDisable(GL_BLEND);
    }
    glDisableClientState(GL_VERTEX_ARRAY);
}

/* Box-filters the ss-times supersampled RGBA buffer (bottom row first) into
 * img at (x, y). */
static void downsample(elsa_render_image *img, const uint8_t *buf, int32_t pw, int32_t ph,
                       int32_t ss, int32_t x, int32_t y)
{
    int32_t bw = pw * ss, bh = ph * ss;
    for (int32_t j = 0; j < ph; j++)
        for (int32_t i = 0; i < pw; i++) {
            unsigned sum[3] = {0, 0, 0};
            for (int32_t dy = 0; dy < ss; dy++) {
                const uint8_t *row = buf + 4 * (size_t)(bh - 1 - (j * ss + dy)) * (size_t)bw;
                for (int32_t dx = 0; dx < ss; dx++)
                    for (int k = 0; k < 3; k++)
                        sum[k] += row[4 * (i * ss + dx) + k];
            }
            int32_t X = x + i, Y = y + j;
            if (X < 0 || Y < 0 || X >= img->width || Y >= img->height)
                continue;
            uint8_t *q = img->rgb + 3 * ((size_t)Y * (size_t)img->width + (size_t)X);
            for (int k = 0; k < 3; k++)
                q[k] = (uint8_t)((sum[k] + (unsigned)(ss * ss) / 2) / (unsigned)(ss * ss));
        }
}

int elsa_render_sheet(elsa_context *ctx, const elsa_render_item *items, int32_t n,
                      const elsa_render_options *opts, elsa_render_image **out)
{
    if (!out)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_render_sheet: NULL out");
    elsa_render_options o = opts ? *opts : elsa_render_options_default();
    int rc = check_input(ctx, items, n, &o);
    if (rc)
        return rc;
    double lo, hi;
    scalar_range(items, n, &o, &lo, &hi);
    layout L;
    rc = make_layout(ctx, &o, lo, hi, &L);
    if (rc)
        return rc;
    elsa_render_image *img = NULL;
    rc = elsa_render_image_alloc(ctx, L.W, L.H, &img);
    if (rc)
        return rc;
    uint8_t bg[3];
    to_rgb8(o.background, bg);
    elsa_render_image_fill(img, 0, 0, L.W, L.H, bg);

    int32_t ss = o.supersample, bw = L.pw * ss, bh = L.ph * ss;
    uint8_t *buf = elsa_malloc(ctx, (size_t)bw * (size_t)bh, 4);
    item_arrays *arrays = elsa_malloc(ctx, (size_t)n, sizeof *arrays);
    if (!buf || !arrays) {
        elsa_free(buf);
        elsa_free(arrays);
        elsa_render_image_free(&img);
        return ELSA_ENOMEM;
    }
    for (int32_t i = 0; i < n && !rc; i++)
        rc = item_arrays_build(ctx, &items[i], &o, lo, hi, &arrays[i]);
    if (rc)
        goto done;

    pthread_mutex_lock(&render_lock);
    OSMesaContext gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!gl || !OSMesaMakeCurrent(gl, buf, GL_UNSIGNED_BYTE, bw, bh)) {
        if (gl)
            OSMesaDestroyContext(gl);
        pthread_mutex_unlock(&render_lock);
        rc = elsa_error(ctx, ELSA_EIO, "OSMesa cannot create a %dx%d offscreen context", bw, bh);
        goto done;
    }
    gl_setup(&o);
    glViewport(0, 0, bw, bh);
    camera cam;
    camera_basis(&o, &cam);
    double aspect = (double)L.pw / L.ph;
    if (o.fit == ELSA_RENDER_FIT_UNION)
        camera_fit(&cam, items, n, -1, &o, aspect);
    int32_t panels = o.cols * o.rows;
    for (int32_t p = 0; p < panels; p++) {
        int used = 0;
        for (int32_t i = 0; i < n; i++)
            used |= items[i].panel == p;
        int32_t px = L.x0 + (p % o.cols) * L.pw, py = L.y0 + (p / o.cols) * (L.ph + L.cap_h);
        if (used) {
            if (o.fit == ELSA_RENDER_FIT_PANEL)
                camera_fit(&cam, items, n, p, &o, aspect);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            gl_camera(&cam);
            for (int32_t i = 0; i < n; i++)
                if (items[i].panel == p)
                    gl_draw(&arrays[i], items[i].mesh->F, &o,
                            L.ph / (2 * cam.half_h * (cam.ortho ? 1 : cam.D / cam.znear)));
            glFinish();
            downsample(img, buf, L.pw, L.ph, ss, px, py);
        }
        if (p < o.n_captions && o.captions && o.captions[p] && o.captions[p][0])
            draw_caption(img, &L, px, py + L.ph, o.captions[p]);
    }
    OSMesaMakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(gl);
    pthread_mutex_unlock(&render_lock);
    if (o.colorbar)
        draw_colorbar(img, &L, &o);
done:
    for (int32_t i = 0; i < n; i++)
        item_arrays_free(&arrays[i]);
    elsa_free(arrays);
    elsa_free(buf);
    if (rc) {
        elsa_render_image_free(&img);
        return rc;
    }
    *out = img;
    return ELSA_OK;
}

#endif
