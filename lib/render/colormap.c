/* elsa render: colour maps, and edge values moved to faces or vertices. */
#include "render/colormap.h"

#include <math.h>
#include <strings.h>

/* viridis (van der Walt & Smith, matplotlib's default) at t = 0, 1/8, ..., 1:
 * #440154 #472D7B #3B528B #2C728E #21918C #28AE80 #5DC863 #AADC32 #FDE725. */
static const float viridis[9][3] = {
    {0.267f, 0.004f, 0.329f}, {0.278f, 0.176f, 0.482f}, {0.231f, 0.322f, 0.545f},
    {0.173f, 0.447f, 0.557f}, {0.129f, 0.569f, 0.549f}, {0.157f, 0.682f, 0.502f},
    {0.365f, 0.784f, 0.388f}, {0.667f, 0.863f, 0.196f}, {0.992f, 0.906f, 0.145f}};

/* Moreland's cool-warm at t = 0, 1/8, ..., 1. */
static const float coolwarm[9][3] = {
    {0.230f, 0.299f, 0.754f}, {0.358f, 0.481f, 0.904f}, {0.502f, 0.646f, 0.984f},
    {0.651f, 0.775f, 0.998f}, {0.865f, 0.865f, 0.865f}, {0.957f, 0.754f, 0.657f},
    {0.961f, 0.603f, 0.484f}, {0.887f, 0.413f, 0.325f}, {0.706f, 0.016f, 0.150f}};

static void table(const float (*tab)[3], int n, double t, float rgb[3])
{
    double s = t * (n - 1);
    int i = (int)floor(s);
    if (i >= n - 1)
        i = n - 2;
    double a = s - i;
    for (int k = 0; k < 3; k++)
        rgb[k] = (float)((1 - a) * tab[i][k] + a * tab[i + 1][k]);
}

void elsa_render_colormap_eval(elsa_render_colormap map, double t, float rgb[3])
{
    if (isnan(t)) {
        rgb[0] = rgb[1] = rgb[2] = 0.6f;
        return;
    }
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    if (map == ELSA_RENDER_COOLWARM)
        table(coolwarm, 9, t, rgb);
    else
        table(viridis, 9, t, rgb);
}

int elsa_render_colormap_parse(const char *name, elsa_render_colormap *map)
{
    if (!strcasecmp(name, "viridis"))
        *map = ELSA_RENDER_VIRIDIS;
    else if (!strcasecmp(name, "coolwarm"))
        *map = ELSA_RENDER_COOLWARM;
    else
        return -1;
    return 0;
}

void elsa_render_edge_to_face(const elsa_topology *t, const double *edge, double *face)
{
    for (int32_t f = 0; f < t->F; f++)
        face[f] = (edge[t->face_edges[3 * f]] + edge[t->face_edges[3 * f + 1]] +
                   edge[t->face_edges[3 * f + 2]]) / 3;
}

void elsa_render_edge_to_vertex(const elsa_topology *t, const double *edge, double *vertex)
{
    for (int32_t v = 0; v < t->V; v++) {
        double sum = 0;
        int32_t d = elsa_topology_degree(t, v);
        for (int32_t i = t->ring_start[v]; i < t->ring_start[v + 1]; i++)
            sum += edge[t->ring_edge[i]];
        vertex[v] = d > 0 ? sum / d : NAN;
    }
}
