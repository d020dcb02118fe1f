/* elsa render: RGB images and PNG files (libpng). */
#include "render/image.h"
#include "core/file.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef ELSA_HAVE_RENDER
#include <png.h>
#endif

enum { MAX_SIDE = 16384 };

int elsa_render_image_alloc(elsa_context *ctx, int32_t width, int32_t height,
                            elsa_render_image **out)
{
    if (!out)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_render_image_alloc: NULL out");
    if (width < 1 || height < 1 || width > MAX_SIDE || height > MAX_SIDE)
        return elsa_error(ctx, ELSA_EUSAGE, "image size %dx%d outside 1x1 .. %dx%d", width,
                          height, MAX_SIDE, MAX_SIDE);
    elsa_render_image *img = elsa_malloc(ctx, 1, sizeof *img);
    if (!img)
        return ELSA_ENOMEM;
    img->rgb = elsa_malloc(ctx, (size_t)width * (size_t)height, 3);
    if (!img->rgb) {
        elsa_free(img);
        return ELSA_ENOMEM;
    }
    memset(img->rgb, 255, (size_t)width * (size_t)height * 3);
    img->width = width;
    img->height = height;
    *out = img;
    return ELSA_OK;
}

void elsa_render_image_free(elsa_render_image **img)
{
    if (!img || !*img)
        return;
    elsa_free((*img)->rgb);
    elsa_free(*img);
    *img = NULL;
}

void elsa_render_image_fill(elsa_render_image *img, int32_t x, int32_t y, int32_t w, int32_t h,
                            const uint8_t rgb[3])
{
    int32_t x0 = x < 0 ? 0 : x, y0 = y < 0 ? 0 : y;
    int32_t x1 = x + w > img->width ? img->width : x + w;
    int32_t y1 = y + h > img->height ? img->height : y + h;
    for (int32_t j = y0; j < y1; j++)
        for (int32_t i = x0; i < x1; i++)
            memcpy(img->rgb + 3 * ((size_t)j * (size_t)img->width + (size_t)i), rgb, 3);
}

#ifndef ELSA_HAVE_RENDER

int elsa_render_available(void) { return 0; }

int elsa_render_png_write(elsa_context *ctx, const char *path, const elsa_render_image *img)
{
    (void)img;
    return elsa_error(ctx, ELSA_EIO,
                      "%s: elsa was built without rendering (meson option render: needs "
                      "libosmesa6-dev and libpng-dev)", path ? path : "PNG");
}

int elsa_render_png_read(elsa_context *ctx, const char *path, elsa_render_image **out)
{
    (void)out;
    return elsa_render_png_write(ctx, path, NULL);
}

#else

int elsa_render_available(void) { return 1; }

/* A temporary file ".<name>.XXXXXX" beside path: fd and name, or -1. */
static int temp_beside(const char *path, char *name, size_t size)
{
    const char *slash = strrchr(path, '/');
    size_t dir = slash ? (size_t)(slash - path + 1) : 0;
    if ((size_t)snprintf(name, size, "%.*s.%s.XXXXXX", (int)dir, path, path + dir) >= size) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return elsa_file_temp(name);
}

typedef struct png_failure {
    char message[256];
    int oom; /* the failure was an allocation (ELSA_ENOMEM, not bad input) */
} png_failure;

static void png_on_error(png_structp png, png_const_charp msg)
{
    png_failure *f = png_get_error_ptr(png);
    snprintf(f->message, sizeof f->message, "%s", msg);
    png_longjmp(png, 1);
}

static void png_on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* Writes img to an open FILE; 0 or -1 with f->message set. */
static int png_to_file(FILE *fp, const elsa_render_image *img, png_failure *f)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, f, png_on_error,
                                              png_on_warning);
    if (!png) {
        snprintf(f->message, sizeof f->message, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        if (!info)
            snprintf(f->message, sizeof f->message, "out of memory");
        png_destroy_write_struct(&png, info ? &info : NULL);
        return -1;
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)img->width, (png_uint_32)img->height, 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 6);
    png_write_info(png, info);
    for (int32_t y = 0; y < img->height; y++)
        png_write_row(png, img->rgb + 3 * (size_t)y * (size_t)img->width);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return 0;
}

int elsa_render_png_write(elsa_context *ctx, const char *path, const elsa_render_image *img)
{
    if (!path || !img)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_render_png_write: NULL argument");
    char tmp[4096];
    int fd = temp_beside(path, tmp, sizeof tmp);
    if (fd < 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot create a temporary file beside it: %s",
                          path, strerror(errno));
    FILE *fp = fdopen(fd, "wb");
    if (!fp) {
        int e = errno;
        close(fd);
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: %s", path, strerror(e));
    }
    png_failure f = {{0}, 0};
    int bad = png_to_file(fp, img, &f);
    if (!bad && (fflush(fp) != 0 || fsync(fileno(fp)) != 0)) {
        snprintf(f.message, sizeof f.message, "%s", strerror(errno));
        bad = 1;
    }
    if (fclose(fp) != 0 && !bad) {
        snprintf(f.message, sizeof f.message, "%s", strerror(errno));
        bad = 1;
    }
    if (bad) {
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write PNG: %s", path, f.message);
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot rename %s to it: %s", path, tmp,
                          strerror(e));
    }
    return ELSA_OK;
}

/* Reads into *out; 0, or -1 with f->message set. */
static int png_from_file(elsa_context *ctx, FILE *fp, elsa_render_image **out, png_failure *f)
{
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, f, png_on_error,
                                             png_on_warning);
    if (!png) {
        snprintf(f->message, sizeof f->message, "out of memory");
        f->oom = 1;
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    /* volatile: what is allocated before a longjmp must be freed after it */
    elsa_render_image *volatile img = NULL;
    uint8_t *volatile row = NULL;
    png_bytep *volatile pointers = NULL;
    if (!info || setjmp(png_jmpbuf(png))) {
        if (!info) {
            snprintf(f->message, sizeof f->message, "out of memory");
            f->oom = 1;
        }
        png_destroy_read_struct(&png, info ? &info : NULL, NULL);
        elsa_render_image *tmp = img;
        elsa_render_image_free(&tmp);
        elsa_free(row);
        elsa_free(pointers);
        return -1;
    }
    png_init_io(png, fp);
    png_read_info(png, info);
    png_set_expand(png);
    png_set_strip_16(png);
    png_set_gray_to_rgb(png);
    png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
    (void)png_set_interlace_handling(png);
    png_read_update_info(png, info);
    png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    elsa_render_image *im = NULL;
    if (w > MAX_SIDE || h > MAX_SIDE)
        png_error(png, "image too large");
    if (elsa_render_image_alloc(ctx, (int32_t)w, (int32_t)h, &im)) {
        f->oom = 1;
        png_error(png, "out of memory");
    }
    img = im;
    size_t stride = png_get_rowbytes(png, info);
    uint8_t *rows = elsa_malloc(ctx, h, stride);
    png_bytep *ptrs = elsa_malloc(ctx, h, sizeof *ptrs);
    row = rows;
    pointers = ptrs;
    if (!rows || !ptrs) {
        f->oom = 1;
        png_error(png, "out of memory");
    }
    for (png_uint_32 y = 0; y < h; y++)
        ptrs[y] = rows + y * stride;
    png_read_image(png, ptrs);
    pointers = NULL;
    elsa_free(ptrs);
    png_read_end(png, NULL);
    for (png_uint_32 y = 0; y < h; y++)
        for (png_uint_32 x = 0; x < w; x++) {
            const uint8_t *p = rows + y * stride + 4 * x;
            uint8_t *q = im->rgb + 3 * ((size_t)y * w + x);
            for (int k = 0; k < 3; k++) /* composite on white */
                q[k] = (uint8_t)((p[k] * p[3] + 255 * (255 - p[3]) + 127) / 255);
        }
    elsa_free(rows);
    png_destroy_read_struct(&png, &info, NULL);
    *out = im;
    return 0;
}

int elsa_render_png_read(elsa_context *ctx, const char *path, elsa_render_image **out)
{
    if (!path || !out)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_render_png_read: NULL argument");
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    uint8_t sig[8];
    if (fread(sig, 1, 8, fp) != 8 || png_sig_cmp(sig, 0, 8)) {
        fclose(fp);
        return elsa_error(ctx, ELSA_EINPUT, "%s: not a PNG file", path);
    }
    rewind(fp);
    png_failure f = {{0}, 0};
    int bad = png_from_file(ctx, fp, out, &f);
    fclose(fp);
    if (bad && f.oom)
        return elsa_error(ctx, ELSA_ENOMEM, "%s: %s", path, f.message);
    if (bad)
        return elsa_error(ctx, ELSA_EINPUT, "%s: bad PNG: %s", path, f.message);
    return ELSA_OK;
}

#endif
