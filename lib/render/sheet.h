/* elsa render: shaded offscreen pictures of meshes, one panel or a contact
 * sheet (a grid of panels with captions), with real depth testing.
 *
 * Rendering runs on OSMesa (Mesa's offscreen software OpenGL, llvmpipe) with
 * legacy OpenGL: no display, no GPU.  Each panel is rendered at `supersample`
 * times its size and box-filtered down (antialiasing).  Lighting: a headlight
 * from just above-left of the camera, a weaker fill light from lower right,
 * some ambient; both sides of a face are lit (open meshes show their inside
 * slightly darker).  Smooth shading keeps creases sharper than 40 degrees
 * (a tetrahedron stays faceted, a sphere is smooth); flat shading lights
 * every face with its own normal.
 *
 * Layout of the image (width x height pixels, background white):
 *
 *     +---------+---------+---------+-----+
 *     | panel 0 | panel 1 | panel 2 |     |   panels in row-major order,
 *     | caption | caption | caption | bar |   captions centred under each,
 *     +---------+---------+---------+     |   the colour bar (if any) in a
 *     | panel 3 | ...                     |   strip at the right with the
 *     +---------+---------+---------+-----+   range's labels beside it.
 *
 * The caption strip below each row is present when any caption is set.
 * Camera: looking at the scene from direction `view` (from the scene toward
 * the camera; front = +z, y up), perspective with a vertical field of view
 * `fov_degrees` (0: orthographic), moved back until everything fits with a
 * margin.  ELSA_RENDER_FIT_UNION fits one camera to all meshes of all
 * panels together (the SAME camera in every panel, so a mode walk or a
 * sequence shows the motion as it is); ELSA_RENDER_FIT_PANEL fits each panel
 * to its own meshes.
 *
 * Thread safety: OSMesa calls are serialised by an internal mutex.
 */
#ifndef ELSA_RENDER_SHEET_H
#define ELSA_RENDER_SHEET_H

#include "mesh/mesh.h"
#include "render/colormap.h"
#include "render/image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum elsa_render_scalar_kind {
    ELSA_RENDER_SCALAR_NONE = 0,
    ELSA_RENDER_SCALAR_VERTEX = 1,   /* scalar holds mesh->V values */
    ELSA_RENDER_SCALAR_FACE = 2      /* scalar holds mesh->F values */
} elsa_render_scalar_kind;

typedef enum elsa_render_fit {
    ELSA_RENDER_FIT_UNION = 0,       /* one camera for every panel (default) */
    ELSA_RENDER_FIT_PANEL = 1        /* each panel framed on its own meshes */
} elsa_render_fit;

/* One mesh to draw.  Several items may share a panel (drawn into one scene,
 * depth-tested against each other). */
typedef struct elsa_render_item {
    const elsa_mesh *mesh;           /* must pass elsa_mesh_check */
    int32_t panel;                   /* 0 .. cols * rows - 1, row-major */
    float color[3];                  /* in [0, 1]; used when there is no scalar */
    const double *scalar;            /* NULL, or values per scalar_kind */
    elsa_render_scalar_kind scalar_kind;
} elsa_render_item;

typedef struct elsa_render_options {
    int32_t width, height;           /* the whole image; 0: from the panel size */
    int32_t panel_width, panel_height; /* used when width/height are 0 (default 400) */
    int32_t cols, rows;              /* the grid (default 1 x 1) */
    double view[3];                  /* toward the camera (default 0, 0, 1: front) */
    double up[3];                    /* default 0, 1, 0 (replaced when parallel to view) */
    double fov_degrees;              /* default 20; 0 = orthographic */
    elsa_render_fit fit;             /* default ELSA_RENDER_FIT_UNION */
    double margin;                   /* free border, fraction of the panel (default 0.05) */
    int flat;                        /* 1: flat shading (default 0: smooth) */
    int wireframe;                   /* 1: draw the edges over the surface */
    float wire_color[3];             /* default 0.1, 0.1, 0.1 */
    int32_t supersample;             /* 1 .. 4 (default 2) */
    const char *const *captions;     /* NULL or n_captions strings (NULL = none) */
    int32_t n_captions;              /* <= cols * rows */
    elsa_render_colormap colormap;   /* default ELSA_RENDER_VIRIDIS */
    double range_lo, range_hi;       /* colour map range; NaN (default): the
                                      * min and max over all finite scalars,
                                      * made symmetric about 0 for coolwarm
                                      * when the values change sign */
    int colorbar;                    /* 1: draw the colour bar and its range */
    const char *colorbar_label;      /* NULL or a title above the bar */
    float background[3];             /* default white */
} elsa_render_options;

/* The defaults documented above. */
ELSA_API elsa_render_options elsa_render_options_default(void);

/* A pleasant distinct colour for mesh i (i >= 0, cycles after 8): a light
 * steel blue first, then coral, green, gold, ... */
ELSA_API void elsa_render_palette(int32_t i, float rgb[3]);

/* Parses a view: front back left right top bottom iso, or "x,y,z" (a
 * direction from the scene toward the camera, not zero).  Sets view and a
 * suitable up vector.  Returns 0, or -1 when text is not a view. */
ELSA_API int elsa_render_view_parse(const char *text, double view[3], double up[3]);

/* Parses an axis: x, y, z, -x, -y, -z (or +x, ...) into a unit vector.
 * Returns 0, or -1 when text is none of them. */
ELSA_API int elsa_render_axis_parse(const char *text, double axis[3]);

/* The up axis the n meshes were most likely modelled with: +z when the
 * extent of all their positions along z exceeds 1.25 times the extent
 * along y (a z-up model: figures, animals and heads are taller than deep
 * or wide), else +y (the y-up convention of OBJ files and of the views
 * above).  Meshes without vertices are skipped; none at all give +y. */
ELSA_API void elsa_render_up_axis(const elsa_mesh *const *meshes, int32_t n, double axis[3]);

/* elsa_render_view_parse for a model whose up is axis (a unit coordinate
 * axis): the named views are those of the y-up frame turned so that +y goes
 * to axis (front of a z-up model: view (0, -1, 0), up (0, 0, 1); of an
 * x-up model: view (0, 0, 1), up (1, 0, 0)); a direction "x,y,z" keeps its
 * world coordinates and gets axis as its up (unless parallel to it, as in
 * elsa_render_view_parse).  Returns 0, or -1 when text is not a view or
 * axis not a coordinate axis. */
ELSA_API int elsa_render_view_parse_up(const char *text, const double axis[3], double view[3],
                                       double up[3]);

/* Renders the n items into a new image (*out, free with
 * elsa_render_image_free).  Errors:
 *   ELSA_EUSAGE  n < 1, a panel outside the grid, more captions than panels,
 *                a bad option (size, supersample, zero view), panels smaller
 *                than 16 x 16 pixels for the image size and grid;
 *   ELSA_EINPUT  an invalid mesh (elsa_mesh_check's message, prefixed
 *                "mesh <i>: "), a mesh without faces, a scalar without a
 *                kind or the wrong kind;
 *   ELSA_EIO     OSMesa cannot create a context, or elsa was built without
 *                rendering;
 *   ELSA_ENOMEM. */
ELSA_API int elsa_render_sheet(elsa_context *ctx, const elsa_render_item *items, int32_t n,
                               const elsa_render_options *opts, elsa_render_image **out);

/* One mesh in one panel, coloured opts-wise (colour = palette 0); opts may be
 * NULL (defaults). */
ELSA_API int elsa_render_mesh(elsa_context *ctx, const elsa_mesh *m,
                              const elsa_render_options *opts, elsa_render_image **out);

#ifdef __cplusplus
}
#endif
#endif
