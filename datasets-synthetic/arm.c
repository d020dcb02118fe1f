/* elsa synth: the arm (paper Fig. 3): a capped cylinder straight, bent by
 * linear blend skinning, and bent by a length-preserving arc bend. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synth_internal.h"

typedef struct arm_state {
    double bound;
} arm_state;

static void free_arm_state(void *p)
{
    elsa_free(p);
}

int elsa_synth_arm(elsa_context *ctx, const elsa_synth_shape_options *opts,
                   elsa_synth_set **out)
{
    elsa_synth_shape_options o = opts ? *opts : elsa_synth_shape_options_default();
    int rc = synth_check_shape_options(ctx, &o);
    if (rc)
        return rc;
    const double r = 0.5, L = 10.0, joint_half = 0.5, bend_len = 5.0;
    const double phi = o.angle * M_PI / 180.0;
    double h = sqrt(2.0 * M_PI * r * (M_PI * r + L) / o.vertices);
    int32_t nt = (int32_t)lround(2.0 * M_PI * r / h), nc = (int32_t)lround(M_PI / 2 * r / h);
    int32_t nm = (int32_t)lround(L / h);
    if (nt < 4)
        nt = 4;
    if (nc < 1)
        nc = 1;
    if (nm < 2)
        nm = 2;
    int32_t nr = 2 * nc + nm - 1, V = nr * nt + 2, F = 2 * nt * nr;
    static const char *const keys[] = {"pose", "angle", "max_rel_change", "bound"};
    elsa_synth_set *s = NULL;
    if ((rc = synth_set_alloc(ctx, "arm", 3, V, F, 4, keys, 1, &s)))
        return rc;
    arm_state *st = elsa_malloc(ctx, 1, sizeof *st);
    if (!st) {
        elsa_synth_set_free(&s);
        return ELSA_ENOMEM;
    }
    s->priv->state = st;
    s->priv->free_state = free_arm_state;
    synth_tube_faces(nr, nt, s->faces);
    double *S = s->priv->X_all, *B1 = S + 3 * (size_t)V, *B2 = B1 + 3 * (size_t)V;
    /* straight, along x: cap A rings j = 1..nc, cylinder rings, cap B */
    for (int32_t ring = -1; ring <= nr; ring++) {
        double x, rad;
        int32_t cnt = nt, base;
        if (ring == -1 || ring == nr) {
            x = (ring == -1 ? -1 : 1) * (L / 2 + r), rad = 0, cnt = 1;
            base = ring == -1 ? 0 : V - 1;
        } else {
            base = 1 + ring * nt;
            if (ring < nc) {
                double a = M_PI / 2 * (ring + 1) / nc;
                x = -L / 2 - r * cos(a), rad = r * sin(a);
            } else if (ring >= nc + nm - 1) {
                double a = M_PI / 2 * (nr - ring) / nc;
                x = L / 2 + r * cos(a), rad = r * sin(a);
            } else {
                x = -L / 2 + L * (ring - nc + 1) / nm, rad = r;
            }
        }
        for (int32_t k = 0; k < cnt; k++) {
            double th = 2.0 * M_PI * k / nt, *p = S + 3 * (base + k);
            p[0] = x, p[1] = rad * cos(th), p[2] = rad * sin(th);
        }
    }
    /* linear blend skinning: forearm bone rotated by phi about z at the elbow */
    const double c = cos(phi), sn = sin(phi);
    for (int32_t v = 0; v < V; v++) {
        const double *p = S + 3 * v;
        double t = (p[0] + joint_half) / (2 * joint_half);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double w = t * t * (3 - 2 * t);
        double q0 = c * p[0] - sn * p[1], q1 = sn * p[0] + c * p[1];
        B1[3 * v] = (1 - w) * p[0] + w * q0;
        B1[3 * v + 1] = (1 - w) * p[1] + w * q1;
        B1[3 * v + 2] = p[2];
        synth_arc_bend(-bend_len / 2, bend_len, phi, p, B2 + 3 * v);
    }
    double lmax = 0;
    for (int32_t f = 0; f < F; f++)
        for (int k = 0; k < 3; k++) {
            const double *a = S + 3 * s->faces[3 * f + k], *b = S + 3 * s->faces[3 * f + (k + 1) % 3];
            lmax = fmax(lmax, sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                   (a[2] - b[2]) * (a[2] - b[2])));
        }
    double rho = phi > 0 ? bend_len / phi : INFINITY;
    st->bound = phi > 0 ? r / rho + (lmax / rho) * (lmax / rho) / 8 : 1e-15;
    static const char *const pose[3] = {"straight", "lbs", "bend"};
    for (int32_t m = 0; m < 3 && !rc; m++) {
        double change = synth_max_rel_change(F, s->faces, S, S + 3 * (size_t)V * m);
        if (!(rc = synth_set_name(ctx, s, m, "%s", pose[m])) &&
            !(rc = synth_set_value(ctx, s, m, 0, "%s", pose[m])) &&
            !(rc = synth_set_value(ctx, s, m, 1, "%.17g", m ? o.angle : 0.0)) &&
            !(rc = synth_set_value(ctx, s, m, 2, "%.17g", change)))
            rc = m == 2 ? synth_set_value(ctx, s, m, 3, "%.17g", st->bound)
                        : synth_set_value(ctx, s, m, 3, "%s", "");
    }
    if (rc) {
        elsa_synth_set_free(&s);
        return rc;
    }
    s->genus = 0;
    s->boundary_loops = 0;
    snprintf(s->note, sizeof s->note,
             "arm straight/lbs/bend at %g degrees: V %d F %d; lbs changes lengths by up to "
             "%.3g, the arc bend by %.3g (bound %.3g)",
             o.angle, V, F, synth_max_rel_change(F, s->faces, S, B1),
             synth_max_rel_change(F, s->faces, S, B2), st->bound);
    *out = s;
    return ELSA_OK;
}

double elsa_synth_arm_bound(const elsa_synth_set *s)
{
    if (!s || strcmp(s->kind, "arm") || !s->priv->state)
        return -1;
    return ((const arm_state *)s->priv->state)->bound;
}
