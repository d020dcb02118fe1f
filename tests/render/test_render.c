/* lib/render: pictures (OSMesa), PNG files, the bitmap font, colour maps and
 * gnuplot plots.  Rendering tests skip when elsa was built without it, plot
 * tests when gnuplot is missing. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define REQUIRE_RENDER()                                                         \
    do {                                                                         \
        if (!elsa_render_available()) {                                          \
            print_message("skipped: elsa was built without rendering\n");        \
            skip();                                                              \
        }                                                                        \
    } while (0)

#define REQUIRE_GNUPLOT()                                                        \
    do {                                                                         \
        if (!elsa_plot_available()) {                                            \
            print_message("skipped: gnuplot is not installed\n");                \
            skip();                                                              \
        }                                                                        \
    } while (0)

static const uint8_t *pixel(const elsa_render_image *img, int32_t x, int32_t y)
{
    return img->rgb + 3 * ((size_t)y * (size_t)img->width + (size_t)x);
}

static int is_white(const uint8_t *p) { return p[0] > 250 && p[1] > 250 && p[2] > 250; }

/* Non-white pixels in [x0, x1) x [y0, y1). */
static long ink(const elsa_render_image *img, int32_t x0, int32_t y0, int32_t x1, int32_t y1)
{
    long n = 0;
    for (int32_t y = y0; y < y1; y++)
        for (int32_t x = x0; x < x1; x++)
            n += !is_white(pixel(img, x, y));
    return n;
}

/* A square [-h, h]^2 at depth z facing +z (two triangles). */
static elsa_mesh *square(double h, double z, double x0)
{
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(NULL, 4, 2, &m), 0);
    const double X[12] = {x0 - h, -h, z, x0 + h, -h, z, x0 + h, h, z, x0 - h, h, z};
    const int32_t F[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m->X, X, sizeof X);
    memcpy(m->faces, F, sizeof F);
    return m;
}

static void test_tetrahedron_png(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_tetrahedron();
    elsa_render_options o = elsa_render_options_default();
    o.width = 240;
    o.height = 180;
    o.view[0] = 0.7;
    o.view[1] = 0.45;
    o.view[2] = 1.1;
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_mesh(ctx, m, &o, &img), 0);
    assert_int_equal(img->width, 240);
    assert_int_equal(img->height, 180);
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/tet.png", dir);
    assert_int_equal(elsa_render_png_write(ctx, path, img), 0);
    elsa_render_image *back = NULL;
    assert_int_equal(elsa_render_png_read(ctx, path, &back), 0);
    assert_int_equal(back->width, 240);
    assert_int_equal(back->height, 180);
    assert_memory_equal(back->rgb, img->rgb, (size_t)240 * 180 * 3);
    long n = ink(back, 0, 0, 240, 180), total = 240L * 180;
    print_message("tetrahedron covers %ld of %ld pixels\n", n, total);
    assert_true(n > total / 20);
    assert_true(n < total * 3 / 4);
    /* the corners are background; the centre is shaded (not white, not black) */
    assert_true(is_white(pixel(back, 0, 0)) && is_white(pixel(back, 239, 179)));
    const uint8_t *c = pixel(back, 120, 90);
    assert_false(is_white(c));
    assert_true(c[0] + c[1] + c[2] > 90);
    /* faces at different angles get different shades */
    int shades = 0;
    uint8_t seen[16][3];
    for (int32_t y = 0; y < 180 && shades < 16; y += 3)
        for (int32_t x = 0; x < 240 && shades < 16; x += 3) {
            const uint8_t *p = pixel(back, x, y);
            if (is_white(p))
                continue;
            int k = 0;
            while (k < shades && abs(seen[k][0] - p[0]) + abs(seen[k][1] - p[1]) +
                                         abs(seen[k][2] - p[2]) > 24)
                k++;
            if (k == shades)
                memcpy(seen[shades++], p, 3);
        }
    assert_true(shades >= 2);
    /* no temporary file left beside it */
    int entries = 0;
    char cmd[700];
    snprintf(cmd, sizeof cmd, "ls -A '%s' | wc -l", dir);
    FILE *ls = popen(cmd, "r");
    assert_non_null(ls);
    assert_int_equal(fscanf(ls, "%d", &entries), 1);
    pclose(ls);
    assert_int_equal(entries, 1);
    tu_rmdir_all(dir);
    elsa_render_image_free(&back);
    elsa_render_image_free(&img);
    assert_null(img);
    elsa_render_image_free(&img); /* NULL-safe */
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

/* A near red square in front of a far, larger blue one: the centre is red in
 * either draw order, perspective or orthographic. */
static void test_depth(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *red = square(0.4, 0.7, 0), *blue = square(1.1, -0.6, 0);
    for (int ortho = 0; ortho < 2; ortho++)
        for (int order = 0; order < 2; order++) {
            elsa_render_item items[2];
            memset(items, 0, sizeof items);
            items[order].mesh = red;
            items[order].color[0] = 1;
            items[1 - order].mesh = blue;
            items[1 - order].color[2] = 1;
            elsa_render_options o = elsa_render_options_default();
            o.panel_width = o.panel_height = 120;
            o.fov_degrees = ortho ? 0 : 30;
            elsa_render_image *img = NULL;
            assert_int_equal(elsa_render_sheet(ctx, items, 2, &o, &img), 0);
            const uint8_t *c = pixel(img, 60, 60), *edge = pixel(img, 60, 14);
            print_message("order %d ortho %d: centre %d %d %d, edge %d %d %d\n", order, ortho,
                          c[0], c[1], c[2], edge[0], edge[1], edge[2]);
            assert_true(c[0] > 150 && c[2] < 60);
            assert_true(edge[2] > 150 && edge[0] < 60);
            elsa_render_image_free(&img);
        }
    elsa_mesh_free(&red);
    elsa_mesh_free(&blue);
    elsa_context_free(&ctx);
}

/* Two squares side by side, per-face values 0 and 1: the left shows
 * viridis(0) (purple), the right viridis(1) (yellow), and the colour bar has
 * both ends exactly, yellow above purple. */
static void test_colormap_extremes(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = NULL;
    assert_int_equal(elsa_mesh_alloc(ctx, 6, 4, &m), 0);
    const double X[18] = {-2, -1, 0, 0, -1, 0, 2, -1, 0, 2, 1, 0, 0, 1, 0, -2, 1, 0};
    const int32_t F[12] = {0, 1, 4, 0, 4, 5, 1, 2, 3, 1, 3, 4};
    memcpy(m->X, X, sizeof X);
    memcpy(m->faces, F, sizeof F);
    const double value[4] = {-0.75, -0.75, 2.385, 2.385};
    elsa_render_item item;
    memset(&item, 0, sizeof item);
    item.mesh = m;
    item.scalar = value;
    item.scalar_kind = ELSA_RENDER_SCALAR_FACE;
    elsa_render_options o = elsa_render_options_default();
    o.panel_width = 300;
    o.panel_height = 200;
    o.colorbar = 1;
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), 0);
    assert_true(img->width > 300);
    assert_int_equal(img->height, 200);
    const uint8_t *l = pixel(img, 80, 100), *r = pixel(img, 220, 100);
    print_message("left %d %d %d, right %d %d %d\n", l[0], l[1], l[2], r[0], r[1], r[2]);
    assert_true(l[2] > l[1] + 30 && l[0] > l[1] + 20);   /* purple */
    assert_true(r[0] > r[2] + 60 && r[1] > r[2] + 60);   /* yellow */
    int32_t lo_y = -1, hi_y = -1;
    for (int32_t y = 0; y < img->height; y++)
        for (int32_t x = 300; x < img->width; x++) {
            const uint8_t *p = pixel(img, x, y);
            if (abs(p[0] - 68) + abs(p[1] - 1) + abs(p[2] - 84) <= 3)
                lo_y = y;
            if (hi_y < 0 && abs(p[0] - 253) + abs(p[1] - 231) + abs(p[2] - 37) <= 3)
                hi_y = y;
        }
    print_message("colour bar: viridis(1) at y %d, viridis(0) at y %d\n", hi_y, lo_y);
    assert_true(hi_y >= 0 && lo_y >= 0);
    assert_true(hi_y < lo_y - 50);
    /* the range labels are drawn: dark pixels right of the bar */
    long dark = 0;
    for (int32_t y = 0; y < img->height; y++)
        for (int32_t x = 300; x < img->width; x++) {
            const uint8_t *p = pixel(img, x, y);
            dark += p[0] < 60 && p[1] < 60 && p[2] < 60;
        }
    assert_true(dark > 40);
    elsa_render_image_free(&img);
    /* an explicit range clamps: everything at the top colour */
    o.range_lo = -10;
    o.range_hi = -5;
    o.colorbar = 0;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), 0);
    l = pixel(img, 80, 100);
    assert_true(l[0] > l[2] + 60 && l[1] > l[2] + 60);
    elsa_render_image_free(&img);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

/* A 3x2 sheet of five icospheres: the image is 3 x 2 panels, five panels
 * show a sphere at their centre, the sixth is empty, the panels are apart. */
static void test_grid_layout(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m[5];
    elsa_render_item items[5];
    memset(items, 0, sizeof items);
    for (int i = 0; i < 5; i++) {
        m[i] = tu_icosphere(2);
        for (int32_t v = 0; v < m[i]->V; v++)
            m[i]->X[3 * v] *= 1 + 0.1 * i;  /* shapes differ, same camera */
        items[i].mesh = m[i];
        items[i].panel = i;
        elsa_render_palette(i, items[i].color);
    }
    elsa_render_options o = elsa_render_options_default();
    o.cols = 3;
    o.rows = 2;
    o.panel_width = o.panel_height = 100;
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_sheet(ctx, items, 5, &o, &img), 0);
    assert_int_equal(img->width, 300);
    assert_int_equal(img->height, 200);
    int shown = 0;
    long widths[5];
    for (int p = 0; p < 6; p++) {
        int32_t x0 = (p % 3) * 100, y0 = (p / 3) * 100;
        long n = ink(img, x0, y0, x0 + 100, y0 + 100);
        if (n > 0) {
            shown++;
            assert_false(is_white(pixel(img, x0 + 50, y0 + 50)));
            /* a white border: the fit keeps a margin */
            assert_int_equal(ink(img, x0, y0, x0 + 100, y0 + 1), 0);
            assert_int_equal(ink(img, x0, y0, x0 + 1, y0 + 100), 0);
            widths[p] = 0;
            for (int32_t x = x0; x < x0 + 100; x++)
                widths[p] += !is_white(pixel(img, x, y0 + 50));
        } else
            assert_int_equal(p, 5);
    }
    assert_int_equal(shown, 5);
    /* one camera: the wider spheres look wider */
    for (int p = 1; p < 5; p++)
        assert_true(widths[p] > widths[p - 1]);
    elsa_render_image_free(&img);
    /* per-panel fit: every sphere fills its panel about equally */
    o.fit = ELSA_RENDER_FIT_PANEL;
    assert_int_equal(elsa_render_sheet(ctx, items, 5, &o, &img), 0);
    long w0 = 0, w4 = 0;
    for (int32_t x = 0; x < 100; x++) {
        w0 += !is_white(pixel(img, x, 50));
        w4 += !is_white(pixel(img, 100 + x, 150));
    }
    assert_true(labs(w0 - w4) <= 3);
    elsa_render_image_free(&img);
    /* an explicit size too small for the grid */
    o.width = 40;
    o.height = 40;
    assert_int_equal(elsa_render_sheet(ctx, items, 5, &o, &img), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "too small"));
    for (int i = 0; i < 5; i++)
        elsa_mesh_free(&m[i]);
    elsa_context_free(&ctx);
}

/* A caption puts dark pixels in the strip under its panel only; long ones
 * wrap, never cut. */
static void test_caption(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_octahedron();
    elsa_render_item items[2];
    memset(items, 0, sizeof items);
    for (int i = 0; i < 2; i++) {
        items[i].mesh = m;
        items[i].panel = i;
        elsa_render_palette(0, items[i].color);
    }
    const char *caps[2] = {"mode 1: -2.5 sd", NULL};
    elsa_render_options o = elsa_render_options_default();
    o.cols = 2;
    o.panel_width = o.panel_height = 160;
    o.captions = caps;
    o.n_captions = 2;
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_sheet(ctx, items, 2, &o, &img), 0);
    assert_int_equal(img->width, 320);
    assert_true(img->height > 160);
    long dark0 = 0, dark1 = 0;
    for (int32_t y = 160; y < img->height; y++)
        for (int32_t x = 0; x < 160; x++) {
            const uint8_t *p = pixel(img, x, y), *q = pixel(img, 160 + x, y);
            dark0 += p[0] < 80 && p[1] < 80 && p[2] < 80;
            dark1 += q[0] < 80 && q[1] < 80 && q[2] < 80;
        }
    print_message("caption strip: %ld dark pixels under panel 0, %ld under panel 1\n", dark0,
                  dark1);
    assert_true(dark0 > 50);
    assert_int_equal(dark1, 0);
    elsa_render_image_free(&img);
    /* a long caption wraps at '_' onto a second line (a taller strip: 7 + 2 x 9
     * font pixels instead of 16) rather than being cut; the ink then reaches
     * the second line's rows; an unbreakable one keeps one line */
    o.cols = 1;
    o.n_captions = 1;
    const char *wrap[1] = {"tr_reg_000_subject_alpha"};
    o.captions = wrap;
    o.panel_width = o.panel_height = 120;
    assert_int_equal(elsa_render_sheet(ctx, items, 1, &o, &img), 0);
    assert_int_equal(img->height, 120 + 25);
    long low = 0;
    for (int32_t y = 120 + 3 + 9; y < img->height; y++)
        for (int32_t x = 0; x < 120; x++) {
            const uint8_t *p = pixel(img, x, y);
            low += p[0] < 80 && p[1] < 80 && p[2] < 80;
        }
    assert_true(low > 20);
    elsa_render_image_free(&img);
    const char *one[1] = {"averyveryverylongnamewithoutbreaks"};
    o.captions = one;
    assert_int_equal(elsa_render_sheet(ctx, items, 1, &o, &img), 0);
    assert_int_equal(img->height, 120 + 16);
    elsa_render_image_free(&img);
    o.cols = 2;
    o.panel_width = o.panel_height = 160;
    /* too many captions */
    o.n_captions = 3;
    const char *three[3] = {"a", "b", "c"};
    o.captions = three;
    assert_int_equal(elsa_render_sheet(ctx, items, 2, &o, &img), ELSA_EUSAGE);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

static void assert_vec(const double *v, double x, double y, double z)
{
    assert_double_equal(v[0], x, 1e-15);
    assert_double_equal(v[1], y, 1e-15);
    assert_double_equal(v[2], z, 1e-15);
}

/* The up axis guessed from the extents, and the views of a model with
 * another axis up (no rendering needed). */
static void test_up_axis(void **state)
{
    (void)state;
    double a[3], v[3], u[3];
    elsa_mesh *m = tu_ellipsoid(2, 1, 2, 1); /* tall along y */
    const elsa_mesh *ms[1] = {m};
    elsa_render_up_axis(ms, 1, a);
    assert_vec(a, 0, 1, 0);
    for (int32_t p = 0; p < m->V; p++) { /* the same turned z-up: (x, y, z) -> (x, -z, y) */
        double y = m->X[3 * p + 1], z = m->X[3 * p + 2];
        m->X[3 * p + 1] = -z;
        m->X[3 * p + 2] = y;
    }
    elsa_render_up_axis(ms, 1, a);
    assert_vec(a, 0, 0, 1);
    double none[3];
    elsa_render_up_axis(NULL, 0, none);
    assert_vec(none, 0, 1, 0);
    /* front and top of a z-up model; front of y-up is as before */
    assert_int_equal(elsa_render_view_parse_up("front", a, v, u), 0);
    assert_vec(v, 0, -1, 0);
    assert_vec(u, 0, 0, 1);
    assert_int_equal(elsa_render_view_parse_up("top", a, v, u), 0);
    assert_vec(v, 0, 0, 1);
    assert_int_equal(elsa_render_view_parse_up("left", a, v, u), 0);
    assert_vec(v, -1, 0, 0);
    assert_vec(u, 0, 0, 1);
    assert_int_equal(elsa_render_axis_parse("y", a), 0);
    assert_int_equal(elsa_render_view_parse_up("front", a, v, u), 0);
    assert_vec(v, 0, 0, 1);
    assert_vec(u, 0, 1, 0);
    assert_int_equal(elsa_render_axis_parse("-x", a), 0);
    assert_vec(a, -1, 0, 0);
    assert_int_equal(elsa_render_view_parse_up("front", a, v, u), 0);
    assert_vec(v, 0, 0, 1);
    assert_vec(u, -1, 0, 0);
    /* a world direction keeps its coordinates, with the axis as its up */
    assert_int_equal(elsa_render_axis_parse("+z", a), 0);
    assert_int_equal(elsa_render_view_parse_up("1,2,0", a, v, u), 0);
    assert_vec(v, 1, 2, 0);
    assert_vec(u, 0, 0, 1);
    assert_int_equal(elsa_render_view_parse_up("0,0,5", a, v, u), 0);
    assert_vec(u, 0, 1, 0); /* looking down z: the turned frame's front is up */
    /* bad input */
    assert_int_equal(elsa_render_axis_parse("w", a), -1);
    assert_int_equal(elsa_render_axis_parse("--y", a), -1);
    assert_int_equal(elsa_render_axis_parse(NULL, a), -1);
    double tilted[3] = {0.6, 0.8, 0};
    assert_int_equal(elsa_render_view_parse_up("front", tilted, v, u), -1);
    assert_int_equal(elsa_render_view_parse_up("sideways", a, v, u), -1);
    elsa_mesh_free(&m);
}

static void test_wireframe_and_views(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_icosahedron();
    const char *views[] = {"front", "back", "left", "right", "top", "bottom", "iso", "1,2,3"};
    for (size_t i = 0; i < sizeof views / sizeof *views; i++) {
        elsa_render_options o = elsa_render_options_default();
        o.panel_width = o.panel_height = 80;
        assert_int_equal(elsa_render_view_parse(views[i], o.view, o.up), 0);
        o.wireframe = (int)(i % 2);
        o.flat = (int)(i % 3 == 0);
        elsa_render_image *img = NULL;
        assert_int_equal(elsa_render_mesh(ctx, m, &o, &img), 0);
        long n = ink(img, 0, 0, 80, 80);
        assert_true(n > 800 && n < 80 * 80 * 3 / 4);
        elsa_render_image_free(&img);
    }
    double v[3], up[3];
    assert_int_equal(elsa_render_view_parse("sideways", v, up), -1);
    assert_int_equal(elsa_render_view_parse("0,0,0", v, up), -1);
    assert_int_equal(elsa_render_view_parse("1,2", v, up), -1);
    /* wireframe darkens edges: more dark pixels than without */
    elsa_render_options o = elsa_render_options_default();
    o.panel_width = o.panel_height = 200;
    elsa_render_image *a = NULL, *b = NULL;
    assert_int_equal(elsa_render_mesh(ctx, m, &o, &a), 0);
    o.wireframe = 1;
    assert_int_equal(elsa_render_mesh(ctx, m, &o, &b), 0);
    long da = 0, db = 0;
    for (long i = 0; i < 200L * 200; i++) {
        da += a->rgb[3 * i] + a->rgb[3 * i + 1] + a->rgb[3 * i + 2] < 200;
        db += b->rgb[3 * i] + b->rgb[3 * i + 1] + b->rgb[3 * i + 2] < 200;
    }
    assert_true(db > da + 100);
    elsa_render_image_free(&a);
    elsa_render_image_free(&b);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

static void test_errors(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_tetrahedron();
    elsa_render_item item;
    memset(&item, 0, sizeof item);
    item.mesh = m;
    elsa_render_options o = elsa_render_options_default();
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_sheet(ctx, &item, 0, &o, &img), ELSA_EUSAGE);
    item.panel = 1;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "panel 1 outside"));
    item.panel = 0;
    o.supersample = 5;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_EUSAGE);
    o = elsa_render_options_default();
    o.view[2] = 0;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_EUSAGE);
    o = elsa_render_options_default();
    o.colorbar = 1;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_EUSAGE);
    o = elsa_render_options_default();
    o.range_lo = 2;
    o.range_hi = 1;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_EUSAGE);
    o = elsa_render_options_default();
    double s[4] = {1, 2, 3, 4};
    item.scalar = s;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_EINPUT);
    item.scalar = NULL;
    m->faces[5] = 17;
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "mesh 0: "));
    assert_null(img);
    elsa_mesh_free(&m);
    /* PNG errors */
    assert_int_equal(elsa_render_image_alloc(ctx, 0, 5, &img), ELSA_EUSAGE);
    assert_int_equal(elsa_render_image_alloc(ctx, 4, 4, &img), 0);
    assert_int_equal(elsa_render_png_write(ctx, "/nonexistent-elsa-dir/x.png", img), ELSA_EIO);
    elsa_render_image_free(&img);
    char dir[512], path[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/not.png", dir);
    tu_write_file(path, "this is not a PNG file\n");
    assert_int_equal(elsa_render_png_read(ctx, path, &img), ELSA_EINPUT);
    snprintf(path, sizeof path, "%s/missing.png", dir);
    assert_int_equal(elsa_render_png_read(ctx, path, &img), ELSA_EIO);
    /* a PNG cut short inside its image data: refused, nothing leaked (the
     * row pointers were once lost on libpng's longjmp; ASan checks) */
    assert_int_equal(elsa_render_image_alloc(ctx, 200, 150, &img), 0);
    uint32_t noise = 2463534242u;
    for (size_t i = 0; i < (size_t)200 * 150 * 3; i++) { /* xorshift: incompressible */
        noise ^= noise << 13, noise ^= noise >> 17, noise ^= noise << 5;
        img->rgb[i] = (uint8_t)noise;
    }
    snprintf(path, sizeof path, "%s/whole.png", dir);
    assert_int_equal(elsa_render_png_write(ctx, path, img), 0);
    elsa_render_image_free(&img);
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    static unsigned char buf[1 << 17];
    size_t got = fread(buf, 1, sizeof buf, fp);
    fclose(fp);
    assert_true(got > 4000);
    snprintf(path, sizeof path, "%s/cut.png", dir);
    fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(buf, 1, got / 2, fp), got / 2);
    fclose(fp);
    assert_int_equal(elsa_render_png_read(ctx, path, &img), ELSA_EINPUT);
    assert_null(img);
    assert_non_null(strstr(elsa_context_message(ctx), "cut.png: bad PNG"));
    tu_rmdir_all(dir);
    elsa_context_free(&ctx);
}

/* Every allocation failure is reported as ELSA_ENOMEM, with nothing leaked
 * (run under ASan). */
static void test_fault_injection(void **state)
{
    (void)state;
    REQUIRE_RENDER();
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh *m = tu_icosahedron();
    double value[20];
    for (int f = 0; f < 20; f++)
        value[f] = 0.1 * f;
    elsa_render_item item;
    memset(&item, 0, sizeof item);
    item.mesh = m;
    item.scalar = value;
    item.scalar_kind = ELSA_RENDER_SCALAR_FACE;
    elsa_render_options o = elsa_render_options_default();
    o.panel_width = o.panel_height = 40;
    o.wireframe = 1;
    o.colorbar = 1;
    elsa_render_image *img = NULL;
    elsa_context_fail_allocation(ctx, 0, 0);
    assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), 0);
    long total = elsa_context_fail_allocation(ctx, 0, 0);
    elsa_render_image_free(&img);
    assert_true(total > 3);
    for (long k = 1; k <= total; k++) {
        elsa_context_fail_allocation(ctx, k, 1);
        assert_int_equal(elsa_render_sheet(ctx, &item, 1, &o, &img), ELSA_ENOMEM);
        assert_null(img);
    }
    elsa_context_fail_allocation(ctx, 0, 0);
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
}

static void test_font(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(elsa_render_text_width(1, ""), 0);
    assert_int_equal(elsa_render_text_width(1, "A"), 5);
    assert_int_equal(elsa_render_text_width(2, "abc"), 2 * (3 * 6 - 1));
    assert_int_equal(elsa_render_text_width(1, "ab\nabcd"), 4 * 6 - 1);
    assert_int_equal(elsa_render_text_height(1, "x"), 8);
    assert_int_equal(elsa_render_text_height(3, "x\ny"), 3 * 17);
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_image_alloc(ctx, 60, 20, &img), 0);
    const uint8_t black[3] = {0, 0, 0};
    int32_t w = elsa_render_text(img, 2, 3, 1, black, "Hg_1\x01");
    assert_int_equal(w, 5 * 6 - 1);
    /* ink only inside the text box; every glyph (also the '?' for \x01) inks */
    long inside = 0;
    for (int32_t y = 0; y < 20; y++)
        for (int32_t x = 0; x < 60; x++) {
            int dark = pixel(img, x, y)[0] == 0;
            int in = x >= 2 && x < 2 + w && y >= 3 && y < 3 + 8;
            if (dark)
                assert_true(in);
            inside += dark;
        }
    assert_true(inside > 30);
    for (int c = 0; c < 5; c++) {
        long n = 0;
        for (int32_t y = 3; y < 11; y++)
            for (int32_t x = 2 + 6 * c; x < 7 + 6 * c; x++)
                n += pixel(img, x, y)[0] == 0;
        assert_true(n > 0);
    }
    /* clipped at the image edge without harm */
    elsa_render_text(img, -7, -5, 3, black, "clip me");
    elsa_render_text(img, 55, 15, 2, black, "W");
    elsa_render_image_free(&img);
    elsa_context_free(&ctx);
}

static void test_colormap(void **state)
{
    (void)state;
    float c[3];
    elsa_render_colormap_eval(ELSA_RENDER_VIRIDIS, 0, c);
    assert_double_equal(c[0], 0.267, 0.002);
    assert_double_equal(c[2], 0.329, 0.002);
    elsa_render_colormap_eval(ELSA_RENDER_VIRIDIS, 7.5, c);  /* clamped */
    assert_double_equal(c[0], 0.992, 0.002);
    assert_double_equal(c[1], 0.906, 0.002);
    elsa_render_colormap_eval(ELSA_RENDER_COOLWARM, 0.5, c);
    assert_double_equal(c[0], 0.865, 0.002);
    assert_double_equal(c[2], 0.865, 0.002);
    elsa_render_colormap_eval(ELSA_RENDER_COOLWARM, NAN, c);
    assert_double_equal(c[1], 0.6, 1e-6);
    elsa_render_colormap m;
    assert_int_equal(elsa_render_colormap_parse("CoolWarm", &m), 0);
    assert_int_equal(m, ELSA_RENDER_COOLWARM);
    assert_int_equal(elsa_render_colormap_parse("jet", &m), -1);
    /* edge values to faces and vertices on a tetrahedron */
    elsa_mesh *t = tu_tetrahedron();
    elsa_topology *topo = NULL;
    assert_int_equal(elsa_topology_alloc(NULL, t->V, t->F, t->faces, &topo), 0);
    double edge[6], face[4], vert[4];
    for (int e = 0; e < 6; e++)
        edge[e] = 2.385 * (e + 1);
    elsa_render_edge_to_face(topo, edge, face);
    elsa_render_edge_to_vertex(topo, edge, vert);
    for (int32_t f = 0; f < 4; f++) {
        double want = 0;
        for (int k = 0; k < 3; k++)
            want += edge[topo->face_edges[3 * f + k]] / 3;
        assert_double_equal(face[f], want, 1e-12);
    }
    for (int32_t v = 0; v < 4; v++) {
        double want = 0;
        for (int e = 0; e < 6; e++)
            if (topo->edges[2 * e] == v || topo->edges[2 * e + 1] == v)
                want += edge[e] / 3;
        assert_double_equal(vert[v], want, 1e-12);
    }
    elsa_topology_free(&topo);
    elsa_mesh_free(&t);
}

/* ---- plots ---------------------------------------------------------------- */

static void check_png(const char *path, int32_t w, int32_t h, long min_ink)
{
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_true(st.st_size > 2000);
    if (!elsa_render_available())
        return;
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_png_read(NULL, path, &img), 0);
    assert_int_equal(img->width, w);
    assert_int_equal(img->height, h);
    long n = ink(img, 0, 0, w, h);
    print_message("%s: %ld non-white pixels\n", path, n);
    assert_true(n > min_ink);
    assert_true(n < (long)w * h * 9 / 10);
    elsa_render_image_free(&img);
}

static long coloured(const char *path)
{
    if (!elsa_render_available())
        return 1L << 40; /* cannot read PNGs: no colour check */
    elsa_render_image *img = NULL;
    assert_int_equal(elsa_render_png_read(NULL, path, &img), 0);
    long n = 0;
    for (long i = 0; i < (long)img->width * img->height; i++) {
        int r = img->rgb[3 * i], g = img->rgb[3 * i + 1], b = img->rgb[3 * i + 2];
        int mx = r > g ? (r > b ? r : b) : (g > b ? g : b), mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
        n += mx - mn > 80;
    }
    elsa_render_image_free(&img);
    return n;
}

static void test_plots(void **state)
{
    (void)state;
    REQUIRE_GNUPLOT();
    elsa_context *ctx = elsa_context_alloc();
    char dir[512], csv[600], png[600], gp[600], mat[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(csv, sizeof csv, "%s/scores.csv", dir);
    FILE *f = fopen(csv, "w");
    assert_non_null(f);
    fprintf(f, "name,expression,pc1,pc2,err_a,err_b\n");
    uint64_t seed = 7;
    const char *ex[3] = {"neutral", "happy", "angry"};
    for (int i = 0; i < 30; i++)
        fprintf(f, "s%02d_%s,%s,%.6f,%.6f,%.6f,%.6f\n", i / 3, ex[i % 3], ex[i % 3],
                2.385 * (i % 3) + elsa_splitmix64_uniform(&seed),
                elsa_splitmix64_uniform(&seed) - (i % 3),
                0.01 * i * i + 0.1, 0.3 * sqrt(i + 1.0));
    fclose(f);
    elsa_plot_options o = elsa_plot_options_default();
    o.width = 640;
    o.height = 480;
    o.x = "pc1";
    o.y = "pc2";
    o.color_by = "expression";
    o.title = "PCA scores by expression";
    snprintf(png, sizeof png, "%s/scatter.png", dir);
    assert_int_equal(elsa_plot_scatter(ctx, csv, png, &o), 0);
    check_png(png, 640, 480, 3000);
    assert_true(coloured(png) > 200);
    snprintf(gp, sizeof gp, "%s/scatter.gp", dir);
    struct stat st;
    assert_int_equal(stat(gp, &st), 0);
    /* lines with two curves, log y */
    o.color_by = NULL;
    o.x = "pc1";
    o.y = "err_a,err_b";
    o.logy = 1;
    snprintf(png, sizeof png, "%s/lines.png", dir);
    assert_int_equal(elsa_plot_lines(ctx, csv, png, &o), 0);
    check_png(png, 640, 480, 3000);
    /* bars labelled by name */
    o.logy = 0;
    o.x = "name";
    o.y = "err_b";
    snprintf(png, sizeof png, "%s/bars.png", dir);
    assert_int_equal(elsa_plot_bars(ctx, csv, png, &o), 0);
    check_png(png, 640, 480, 8000);
    assert_true(coloured(png) > 5000);
    /* a labelled distance matrix */
    snprintf(mat, sizeof mat, "%s/dist.csv", dir);
    f = fopen(mat, "w");
    assert_non_null(f);
    fprintf(f, "name,a,b,c,d\n");
    for (int i = 0; i < 4; i++) {
        fprintf(f, "%c", 'a' + i);
        for (int j = 0; j < 4; j++)
            fprintf(f, ",%.4f", abs(i - j) * 1.5);
        fprintf(f, "\n");
    }
    fclose(f);
    snprintf(png, sizeof png, "%s/heat.png", dir);
    assert_int_equal(elsa_plot_heatmap(ctx, mat, png, NULL), 0);
    check_png(png, 800, 600, 50000);
    assert_true(coloured(png) > 50000);
    /* errors */
    o = elsa_plot_options_default();
    o.x = "pc1";
    o.y = "nosuch";
    assert_int_equal(elsa_plot_scatter(ctx, csv, png, &o), ELSA_EUSAGE);
    assert_non_null(strstr(elsa_context_message(ctx), "columns: name, expression"));
    o.y = "pc1,pc2";
    assert_int_equal(elsa_plot_scatter(ctx, csv, png, &o), ELSA_EUSAGE);
    o.y = NULL;
    assert_int_equal(elsa_plot_lines(ctx, csv, png, &o), ELSA_EUSAGE);
    o.y = "4";  /* column numbers */
    o.x = "3";
    snprintf(png, sizeof png, "%s/numbered.png", dir);
    assert_int_equal(elsa_plot_scatter(ctx, csv, png, &o), 0);
    assert_int_equal(elsa_plot_heatmap(ctx, csv, png, NULL), ELSA_EINPUT);
    snprintf(png, sizeof png, "%s/nodir/x.png", dir);
    assert_int_equal(elsa_plot_lines(ctx, csv, png, &o), ELSA_EIO);
    assert_int_equal(elsa_plot_lines(ctx, "/nonexistent.csv", png, &o), ELSA_EIO);
    /* the script's folder missing: the message names the script */
    snprintf(png, sizeof png, "%s/b2.png", dir);
    o.script = "/nonexistent/b2.gp";
    assert_int_equal(elsa_plot_lines(ctx, csv, png, &o), ELSA_EIO);
    assert_non_null(strstr(elsa_context_message(ctx), "/nonexistent/b2.gp: cannot write"));
    assert_int_equal(stat(png, &st), -1);
    o.script = NULL;
    /* gnuplot missing */
    setenv("ELSA_GNUPLOT", "/nonexistent/gnuplot", 1);
    assert_int_equal(elsa_plot_available(), 0);
    snprintf(png, sizeof png, "%s/none.png", dir);
    assert_int_equal(elsa_plot_lines(ctx, csv, png, &o), ELSA_EIO);
    assert_non_null(strstr(elsa_context_message(ctx), "gnuplot not found"));
    unsetenv("ELSA_GNUPLOT");
    assert_int_equal(stat(png, &st), -1);
    tu_rmdir_all(dir);
    elsa_context_free(&ctx);
}

/* The data checks and the refusal to overwrite the input run before gnuplot
 * is looked for, so they are tested with or without it. */
static void expect_plot_error(int (*fn)(elsa_context *, const char *, const char *,
                                        const elsa_plot_options *),
                              const char *csv, const char *png, const elsa_plot_options *o,
                              int code, const char *message)
{
    elsa_context *ctx = elsa_context_alloc();
    assert_int_equal(fn(ctx, csv, png, o), code);
    print_message("%s\n", elsa_context_message(ctx));
    assert_non_null(strstr(elsa_context_message(ctx), message));
    elsa_context_free(&ctx);
}

static void test_plot_input(void **state)
{
    (void)state;
    char dir[512], ok[600], png[600], path[600], other[600];
    struct stat st;
    tu_tmpdir(dir, sizeof dir);
    snprintf(ok, sizeof ok, "%s/ok.csv", dir);
    tu_write_file(ok, "a,b\n1,2\n3,4\n");
    snprintf(png, sizeof png, "%s/o.png", dir);
    elsa_plot_options o = elsa_plot_options_default();
    o.x = "a";
    o.y = "b";
    /* an output that is the input, or both outputs one file */
    o.script = ok;
    expect_plot_error(elsa_plot_scatter, ok, png, &o, ELSA_EUSAGE, "would overwrite the data file");
    snprintf(path, sizeof path, "%s/./ok.csv", dir);
    o.script = path;
    expect_plot_error(elsa_plot_lines, ok, png, &o, ELSA_EUSAGE, "would overwrite the data file");
    o.script = NULL;
    snprintf(path, sizeof path, "%s/link.png", dir);
    assert_int_equal(symlink("ok.csv", path), 0);
    expect_plot_error(elsa_plot_bars, ok, path, &o, ELSA_EUSAGE, "the figure would overwrite");
    snprintf(other, sizeof other, "%s/../%s/o.png", dir, strrchr(dir, '/') + 1);
    o.script = other;
    expect_plot_error(elsa_plot_scatter, ok, png, &o, ELSA_EUSAGE,
                      "the gnuplot script and the figure are the same file");
    o.script = NULL;
    FILE *f = fopen(ok, "r");
    char text[64] = "";
    assert_non_null(f);
    assert_int_equal(fread(text, 1, sizeof text - 1, f), 12);
    fclose(f);
    assert_string_equal(text, "a,b\n1,2\n3,4\n");
    assert_int_equal(stat(png, &st), -1);
    /* ragged rows and values gnuplot cannot plot, every kind */
    struct {
        const char *text, *message;
    } bad[] = {
        {"a,b\n1,2\n3\n", "line 3, column 2 (b): missing (1 field, but line 1, the header, has 2)"},
        {"a,b\n1,2,3\n", "line 2, column 3: extra (3 fields"},
        {"a,b\n1,2\n\n# c\n3,abc\n", "line 5, column 2 (b): 'abc' is not a number"},
        {"a,b\n1,inf\n", "line 2, column 2 (b): 'inf' is not finite"},
        {"a,b\n1,-1e999\n", "line 2, column 2 (b): '-1e999' is not finite"},
        {"a,b\n1,\n", "line 2, column 2 (b): empty, not a number"},
    };
    int (*const kinds[3])(elsa_context *, const char *, const char *,
                          const elsa_plot_options *) = {elsa_plot_scatter, elsa_plot_lines,
                                                        elsa_plot_bars};
    snprintf(path, sizeof path, "%s/bad.csv", dir);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tu_write_file(path, bad[i].text);
        for (int k = 0; k < 3; k++)
            expect_plot_error(kinds[k], path, png, &o, ELSA_EINPUT, bad[i].message);
    }
    tu_write_file(path, "a,b\nx,2\n");
    expect_plot_error(elsa_plot_lines, path, png, &o, ELSA_EINPUT,
                      "line 2, column 1 (a): 'x' is not a number");
    tu_write_file(path, ",a,b\na,0,1\nb,1\n");
    expect_plot_error(elsa_plot_heatmap, path, png, NULL, ELSA_EINPUT,
                      "line 3, column 3: missing");
    tu_write_file(path, "0,1.5\n1\n"); /* no header: the columns have no names */
    expect_plot_error(elsa_plot_heatmap, path, png, NULL, ELSA_EINPUT,
                      "line 2, column 2: missing (1 field, but line 1, the first row, has 2)");
    tu_write_file(path, "0,1\n1,inf\n");
    expect_plot_error(elsa_plot_heatmap, path, png, NULL, ELSA_EINPUT,
                      "line 2, column 2: 'inf' is not finite");
    tu_write_file(path, "a,b"); /* a header alone, no newline */
    expect_plot_error(elsa_plot_heatmap, path, png, NULL, ELSA_EINPUT, "no matrix rows");
    assert_int_equal(stat(png, &st), -1);
    snprintf(path, sizeof path, "%s/o.gp", dir);
    assert_int_equal(stat(path, &st), -1);
    tu_rmdir_all(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tetrahedron_png), cmocka_unit_test(test_depth),
        cmocka_unit_test(test_colormap_extremes), cmocka_unit_test(test_grid_layout),
        cmocka_unit_test(test_caption),         cmocka_unit_test(test_wireframe_and_views),
        cmocka_unit_test(test_up_axis),
        cmocka_unit_test(test_errors),          cmocka_unit_test(test_fault_injection),
        cmocka_unit_test(test_font),            cmocka_unit_test(test_colormap),
        cmocka_unit_test(test_plots),           cmocka_unit_test(test_plot_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
