/* elsa render: RGB images, PNG files and bitmap text.
 *
 * An image is width x height pixels, 3 bytes (R, G, B) each, row-major with
 * the TOP row first: pixel (x, y) is rgb[3 * (y * width + x) + 0..2].
 * Text uses elsa's own embedded 5x7 ASCII bitmap font (font.c; printable
 * ASCII 32..126, other bytes drawn as '?'), scaled by an integer factor: a
 * character cell is 6 s wide and 9 s tall (7 s above the baseline, 1 s of
 * descender, 1 s of line gap).
 */
#ifndef ELSA_RENDER_IMAGE_H
#define ELSA_RENDER_IMAGE_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_render_image {
    int32_t width, height;
    uint8_t *rgb;            /* height x width x 3, top row first, owned */
} elsa_render_image;

/* A width x height image (1 .. 16384 each), every pixel white.
 * Errors: ELSA_EUSAGE (bad size), ELSA_ENOMEM. */
ELSA_API int elsa_render_image_alloc(elsa_context *ctx, int32_t width, int32_t height,
                                     elsa_render_image **out);

/* Frees *img and sets *img = NULL; NULL-safe. */
ELSA_API void elsa_render_image_free(elsa_render_image **img);

/* Fills the rectangle [x, x + w) x [y, y + h), clipped to the image. */
ELSA_API void elsa_render_image_fill(elsa_render_image *img, int32_t x, int32_t y, int32_t w,
                                     int32_t h, const uint8_t rgb[3]);

/* Draws text with its top-left cell corner at (x, y), clipped, scale s >= 1.
 * '\n' starts a new line.  Returns the width in pixels of the widest line. */
ELSA_API int32_t elsa_render_text(elsa_render_image *img, int32_t x, int32_t y, int32_t s,
                                  const uint8_t rgb[3], const char *text);

/* Width and height in pixels text would take at scale s (no drawing). */
ELSA_API int32_t elsa_render_text_width(int32_t s, const char *text);
ELSA_API int32_t elsa_render_text_height(int32_t s, const char *text);

/* Whether elsa was built with rendering (OSMesa and libpng, meson option
 * `render`): 1 or 0.  Without it, elsa_render_sheet and the PNG functions
 * return ELSA_EIO "elsa was built without rendering ...". */
ELSA_API int elsa_render_available(void);

/* Writes img as an 8-bit RGB PNG.  Written to a temporary file
 * ".<name>.XXXXXX" in the same folder and renamed over path, so a failure
 * leaves no partial file.  Errors: ELSA_EIO (cannot create, write, rename;
 * built without rendering), ELSA_EUSAGE (NULL arguments). */
ELSA_API int elsa_render_png_write(elsa_context *ctx, const char *path,
                                   const elsa_render_image *img);

/* Reads a PNG (any bit depth or colour type; alpha is composited on white)
 * into a new RGB image *out, freed by the caller with
 * elsa_render_image_free.  Errors: ELSA_EIO (cannot open), ELSA_EINPUT (not
 * a PNG, corrupt or truncated, or a side above 16384), ELSA_ENOMEM,
 * ELSA_EUSAGE (NULL arguments). */
ELSA_API int elsa_render_png_read(elsa_context *ctx, const char *path, elsa_render_image **out);

#ifdef __cplusplus
}
#endif
#endif
