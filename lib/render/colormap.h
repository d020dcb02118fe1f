/* elsa render: colour maps and the scalar fields they show.
 *
 * A colour map takes t in [0, 1] (clamped; NaN gives mid gray) to an RGB
 * colour in [0, 1]^3.  viridis (sequential, perceptually uniform; the
 * default: errors, magnitudes) and coolwarm (Moreland's diverging map: signed
 * values, the middle of the range is light gray).
 *
 * Edge-indexed values (edge order of mesh/topology.h, e.g. the relative
 * edge-length error |l - l0| / l0) are shown on faces or vertices after
 * averaging with elsa_render_edge_to_face / elsa_render_edge_to_vertex.
 */
#ifndef ELSA_RENDER_COLORMAP_H
#define ELSA_RENDER_COLORMAP_H

#include "mesh/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum elsa_render_colormap {
    ELSA_RENDER_VIRIDIS = 0,
    ELSA_RENDER_COOLWARM = 1
} elsa_render_colormap;

/* The colour of t under map (rgb in [0, 1]). */
ELSA_API void elsa_render_colormap_eval(elsa_render_colormap map, double t, float rgb[3]);

/* The map named "viridis" or "coolwarm" (case-insensitive) in *map;
 * returns 0, or -1 for an unknown name. */
ELSA_API int elsa_render_colormap_parse(const char *name, elsa_render_colormap *map);

/* face[f] = mean of edge[] over the three sides of face f (t->F values). */
ELSA_API void elsa_render_edge_to_face(const elsa_topology *t, const double *edge, double *face);

/* vertex[v] = mean of edge[] over the edges at v (t->V values). */
ELSA_API void elsa_render_edge_to_vertex(const elsa_topology *t, const double *edge,
                                         double *vertex);

#ifdef __cplusplus
}
#endif
#endif
