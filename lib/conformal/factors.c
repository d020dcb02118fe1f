/* elsa conformal: the convex variational problem of Springborn, Schroeder
 * and Pinkall 2008 -- energy, angle defects, cotan Hessian, Newton with a
 * backtracking line search.  See conformal.h for the conventions. */
#include "conformal/conformal.h"

#include <math.h>
#include <string.h>

#include "linalg/spd.h"
#include "mesh/geometry.h"

/* zeta(2n) for n = 1..7; beyond, 1 + 2^-2n + 3^-2n + 4^-2n is exact to
 * 1e-11, and its series coefficient is below 1e-7. */
static const double zeta_even[8] = {0, 1.6449340668482264061, 1.0823232337111381440,
                                    1.0173430619844492373, 1.0040773561979443596,
                                    1.0009945751278179760, 1.0002460865533080447,
                                    1.0000612481350588112};

/* Clausen's Cl2(th) for 0 < th <= pi:
 * th - th log th + th sum_n zeta(2n) / (n (2n+1)) (th / 2 pi)^(2n). */
static double clausen2(double th)
{
    double r = th / (2 * M_PI), r2 = r * r, p = 1, sum = 0;
    for (int n = 1; n < 80; n++) {
        p *= r2;
        double z;
        if (n < 8)
            z = zeta_even[n];
        else
            z = 1 + pow(2, -2 * n) + pow(3, -2 * n) + pow(4, -2 * n);
        double term = z * p / (n * (2.0 * n + 1));
        sum += term;
        if (term < 1e-18 * sum)
            break;
    }
    return th - th * log(th) + th * sum;
}

double elsa_lobachevsky(double x)
{
    if (!isfinite(x))
        return NAN;
    double th = remainder(2 * x, 2 * M_PI); /* in [-pi, pi] */
    if (th == 0)
        return 0;
    return th > 0 ? 0.5 * clausen2(th) : -0.5 * clausen2(-th);
}

elsa_conformal_options elsa_conformal_options_default(void)
{
    elsa_conformal_options o = {.defect_tol = 1e-10,
                                .max_iterations = 100,
                                .pole = -1,
                                .centre = 1,
                                .centre_tol = 1e-13,
                                .align = 1,
                                .final_step = 1};
    return o;
}

void elsa_conformal_lengths(const elsa_topology *t, const double *L, const double *u, double k,
                            double *out)
{
    for (int32_t e = 0; e < t->E; e++)
        out[e] = exp(0.5 * k * (u[t->edges[2 * e]] + u[t->edges[2 * e + 1]])) * L[e];
}

/* Logarithmic lengths lam (side s: faces[3f+s] -> faces[3f+s+1]), angles
 * (corner k opposite side k+1) and degeneracy of face f at factors u. */
static int face_state(const elsa_topology *t, const double *L, const double *u, int32_t f,
                      double lam[3], double alpha[3])
{
    const int32_t *v = t->faces + 3 * f, *fe = t->face_edges + 3 * f;
    double l[3];
    for (int s = 0; s < 3; s++) {
        lam[s] = 2 * log(L[fe[s]]) + u[v[s]] + u[v[(s + 1) % 3]];
        l[s] = exp(0.5 * lam[s]);
    }
    for (int k = 0; k < 3; k++)
        alpha[k] = elsa_corner_angle(l[(k + 1) % 3], l[(k + 2) % 3], l[k]);
    return l[0] >= l[1] + l[2] || l[1] >= l[0] + l[2] || l[2] >= l[0] + l[1];
}

/* The energy; scale (may be NULL) receives the sum of
 * the magnitudes of its terms (for a rounding-level comparison). */
static double energy_lam(const elsa_topology *t, const double *L, const double *Theta,
                         const uint8_t *fixed, const double *u, double *scale)
{
    double E = 0, S = 0;
    for (int32_t f = 0; f < t->F; f++) {
        double lam[3], alpha[3];
        face_state(t, L, u, f, lam, alpha);
        for (int s = 0; s < 3; s++) {
            /* side s lies opposite corner s + 2 */
            double a = (alpha[(s + 2) % 3] - M_PI / 2) * lam[s];
            double b = 2 * elsa_lobachevsky(alpha[s]);
            E += a + b;
            S += fabs(a) + fabs(b);
        }
    }
    for (int32_t i = 0; i < t->V; i++)
        if (!fixed || !fixed[i]) {
            E += Theta[i] * u[i];
            S += fabs(Theta[i] * u[i]);
        }
    if (scale)
        *scale = S;
    return E;
}

double elsa_conformal_energy(const elsa_topology *t, const double *L, const double *Theta,
                             const uint8_t *fixed, const double *u)
{
    return energy_lam(t, L, Theta, fixed, u, NULL);
}

void elsa_conformal_angle_sums(const elsa_topology *t, const double *L, double *sums)
{
    memset(sums, 0, sizeof(double) * (size_t)t->V);
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *v = t->faces + 3 * f, *fe = t->face_edges + 3 * f;
        double l0 = L[fe[0]], l1 = L[fe[1]], l2 = L[fe[2]];
        sums[v[0]] += elsa_corner_angle(l1, l2, l0);
        sums[v[1]] += elsa_corner_angle(l2, l0, l1);
        sums[v[2]] += elsa_corner_angle(l0, l1, l2);
    }
}

/* Angle defects g (nfree) at u; returns max |g|.  sums is V work. */
static double defects(const elsa_topology *t, const double *L, const double *Theta,
                      const int32_t *idx, const double *u, double *sums, double *g)
{
    memset(sums, 0, sizeof(double) * (size_t)t->V);
    for (int32_t f = 0; f < t->F; f++) {
        double lam[3], alpha[3];
        face_state(t, L, u, f, lam, alpha);
        for (int k = 0; k < 3; k++)
            sums[t->faces[3 * f + k]] += alpha[k];
    }
    double worst = 0;
    for (int32_t i = 0; i < t->V; i++)
        if (idx[i] >= 0) {
            g[idx[i]] = Theta[i] - sums[i];
            worst = fmax(worst, fabs(g[idx[i]]));
        }
    return worst;
}

typedef struct newton_ws {
    int32_t n;           /* free vertices */
    int32_t *idx;        /* V: free index or -1 */
    int64_t *edge_slot;  /* E: slot of (i, j) when both free, else -1 */
    int64_t *diag_slot;  /* n */
    const double *L;
    double *sums, *g, *d, *ut, *gt;
    elsa_spd *spd;
} newton_ws;

static void ws_free(newton_ws *w)
{
    elsa_free(w->idx);
    elsa_free(w->edge_slot);
    elsa_free(w->diag_slot);
    elsa_free(w->sums);
    elsa_free(w->g);
    elsa_free(w->d);
    elsa_free(w->ut);
    elsa_free(w->gt);
    elsa_spd_free(&w->spd);
}

static int ws_alloc(elsa_context *ctx, const elsa_topology *t, const double *L,
                    const uint8_t *pinned, newton_ws *w)
{
    memset(w, 0, sizeof *w);
    size_t V = (size_t)t->V, E = (size_t)t->E;
    w->idx = elsa_malloc(ctx, V, sizeof *w->idx);
    w->edge_slot = elsa_malloc(ctx, E, sizeof *w->edge_slot);
    w->L = L;
    w->sums = elsa_malloc(ctx, V, sizeof *w->sums);
    w->ut = elsa_malloc(ctx, V, sizeof *w->ut);
    if (!w->idx || !w->edge_slot || !w->sums || !w->ut)
        return ELSA_ENOMEM;
    for (int32_t i = 0; i < t->V; i++)
        w->idx[i] = pinned[i] ? -1 : w->n++;
    size_t n = (size_t)w->n;
    w->diag_slot = elsa_malloc(ctx, n, sizeof *w->diag_slot);
    w->g = elsa_malloc(ctx, n, sizeof *w->g);
    w->d = elsa_malloc(ctx, n, sizeof *w->d);
    w->gt = elsa_malloc(ctx, n, sizeof *w->gt);
    if (!w->diag_slot || !w->g || !w->d || !w->gt)
        return ELSA_ENOMEM;
    if (w->n == 0)
        return ELSA_OK;
    int32_t *pairs = elsa_malloc(ctx, 2 * E, sizeof *pairs);
    if (!pairs)
        return ELSA_ENOMEM;
    int64_t np = 0;
    for (size_t e = 0; e < E; e++) {
        int32_t i = w->idx[t->edges[2 * e]], j = w->idx[t->edges[2 * e + 1]];
        if (i >= 0 && j >= 0) {
            pairs[2 * np] = i;
            pairs[2 * np + 1] = j;
            np++;
        }
    }
    int32_t *colptr = NULL, *rowind = NULL;
    int rc = elsa_spd_pattern(ctx, w->n, np, pairs, &colptr, &rowind);
    elsa_free(pairs);
    if (!rc)
        rc = elsa_spd_alloc(ctx, w->n, colptr, rowind, &w->spd);
    elsa_free(colptr);
    elsa_free(rowind);
    if (rc)
        return rc;
    for (size_t e = 0; e < E; e++) {
        int32_t i = w->idx[t->edges[2 * e]], j = w->idx[t->edges[2 * e + 1]];
        w->edge_slot[e] = i >= 0 && j >= 0 ? elsa_spd_slot(w->spd, i, j) : -1;
    }
    for (int32_t i = 0; i < w->n; i++)
        w->diag_slot[i] = elsa_spd_slot(w->spd, i, i);
    return ELSA_OK;
}

/* The cotan Laplacian on the free vertices at u; returns its largest
 * diagonal entry. */
static double assemble(const elsa_topology *t, newton_ws *w, const double *u)
{
    double *val = elsa_spd_values(w->spd);
    memset(val, 0, sizeof(double) * (size_t)elsa_spd_nnz(w->spd));
    for (int32_t f = 0; f < t->F; f++) {
        double lam[3], alpha[3];
        if (face_state(t, w->L, u, f, lam, alpha))
            continue; /* degenerate: the extended energy is flat here */
        const int32_t *v = t->faces + 3 * f, *fe = t->face_edges + 3 * f;
        for (int s = 0; s < 3; s++) {
            double c = 0.5 / tan(alpha[(s + 2) % 3]);
            int32_t i = w->idx[v[s]], j = w->idx[v[(s + 1) % 3]];
            if (i >= 0)
                val[w->diag_slot[i]] += c;
            if (j >= 0)
                val[w->diag_slot[j]] += c;
            if (w->edge_slot[fe[s]] >= 0)
                val[w->edge_slot[fe[s]]] -= c;
        }
    }
    double m = 0;
    for (int32_t i = 0; i < w->n; i++)
        m = fmax(m, val[w->diag_slot[i]]);
    return m;
}

static int32_t count_degenerate(const elsa_topology *t, const double *L, const double *u,
                                int32_t *first)
{
    int32_t n = 0;
    *first = -1;
    for (int32_t f = 0; f < t->F; f++) {
        double lam[3], alpha[3];
        if (face_state(t, L, u, f, lam, alpha)) {
            if (!n)
                *first = f;
            n++;
        }
    }
    return n;
}

int elsa_conformal_factors(elsa_context *ctx, const elsa_topology *t, const double *L,
                           const double *Theta, const uint8_t *fixed, double *u,
                           const elsa_conformal_options *opts, elsa_conformal_report *report)
{
    double t0 = elsa_now();
    elsa_conformal_options o = opts ? *opts : elsa_conformal_options_default();
    elsa_conformal_report r = {0};
    r.first_degenerate = -1;
    if (report)
        *report = r;
    if (!t || !L || !Theta || !u)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal factors: NULL argument");
    if (!(o.defect_tol > 0) || !isfinite(o.defect_tol))
        return elsa_error(ctx, ELSA_EUSAGE, "conformal factors: defect tolerance %g is not "
                          "positive and finite", o.defect_tol);
    if (o.max_iterations < 0)
        return elsa_error(ctx, ELSA_EUSAGE, "conformal factors: max_iterations %d < 0",
                          o.max_iterations);
    for (int32_t e = 0; e < t->E; e++)
        if (!(L[e] > 0) || !isfinite(L[e]))
            return elsa_error(ctx, ELSA_EINPUT, "edge %d (%d, %d): length %g is not positive "
                              "and finite", e, t->edges[2 * e], t->edges[2 * e + 1], L[e]);
    for (int32_t i = 0; i < t->V; i++)
        if (!isfinite(u[i]) || ((!fixed || !fixed[i]) && !isfinite(Theta[i])))
            return elsa_error(ctx, ELSA_EINPUT, "vertex %d: initial factor %g or target angle "
                              "sum %g is not finite", i, u[i], Theta[i]);
    uint8_t *pinned = elsa_malloc(ctx, (size_t)t->V, 1);
    if (!pinned)
        return ELSA_ENOMEM;
    int32_t n_fixed = 0;
    for (int32_t i = 0; i < t->V; i++)
        n_fixed += pinned[i] = fixed && fixed[i] ? 1 : 0;
    if (!n_fixed) {
        /* Without a fixed vertex the energy is invariant under u + c only
         * when the targets sum to pi F; pin one vertex then. */
        double sum = 0;
        for (int32_t i = 0; i < t->V; i++)
            sum += Theta[i];
        if (t->n_components != 1 || fabs(sum - M_PI * t->F) > 1e-9 * M_PI * t->F) {
            elsa_free(pinned);
            if (t->n_components != 1)
                return elsa_error(ctx, ELSA_EINPUT, "conformal factors: %d components and no "
                                  "fixed vertex: fix one vertex per component",
                                  t->n_components);
            return elsa_error(ctx, ELSA_EINPUT, "conformal factors: target angle sums add up "
                              "to %.17g, not pi F = %.17g (Gauss-Bonnet), and no vertex is "
                              "fixed", sum, M_PI * t->F);
        }
        pinned[0] = 1;
    }
    newton_ws w;
    int rc = ws_alloc(ctx, t, L, pinned, &w);
    elsa_free(pinned);
    if (rc) {
        ws_free(&w);
        return rc;
    }
    r.free_vertices = w.n;
    double scale = 0;
    double Ecur = energy_lam(t, L, Theta, fixed, u, &scale);
    double dmax = defects(t, L, Theta, w.idx, u, w.sums, w.g);
    r.energy_initial = Ecur;
    r.defect_initial = dmax;
    int final_step = 0; /* the one extra step after convergence */
    for (;;) {
        if (r.iterations >= o.max_iterations)
            break;
        if (dmax <= o.defect_tol) {
            if (!o.final_step || final_step || dmax == 0)
                break;
            final_step = 1;
        }
        double mdiag = assemble(t, &w, u);
        /* The cotan Laplacian with fixed vertices is positive definite unless
         * degenerate faces cut the free vertices off; then shift. */
        double shift = 0;
        rc = elsa_spd_factor(ctx, w.spd, shift);
        r.factorizations++;
        while (rc == ELSA_ENUMERIC && shift < mdiag) {
            shift = shift == 0 ? 1e-12 * fmax(mdiag, 1e-300) : 100 * shift;
            elsa_context_clear(ctx);
            rc = elsa_spd_factor(ctx, w.spd, shift);
            r.factorizations++;
        }
        if (rc)
            break;
        for (int32_t i = 0; i < w.n; i++)
            w.gt[i] = -w.g[i];
        rc = elsa_spd_solve(ctx, w.spd, 1, w.gt, w.d);
        if (rc)
            break;
        double slope = 0;
        for (int32_t i = 0; i < w.n; i++)
            slope += w.g[i] * w.d[i];
        /* Backtracking (Armijo) on the convex energy; in the last steps the
         * energy changes at rounding level, and then a step that lowers the
         * largest defect is taken. */
        double step = 1, Enew = 0, dnew = 0, snew = 0;
        int accepted = 0;
        for (int h = 0; h < 60; h++) {
            memcpy(w.ut, u, sizeof(double) * (size_t)t->V);
            for (int32_t i = 0; i < t->V; i++)
                if (w.idx[i] >= 0)
                    w.ut[i] += step * w.d[w.idx[i]];
            Enew = energy_lam(t, L, Theta, fixed, w.ut, &snew);
            if (isfinite(Enew)) {
                if (Enew <= Ecur + 1e-4 * step * slope) {
                    accepted = 1;
                } else if (fabs(Enew - Ecur) <= 1e-12 * fmax(scale, snew)) {
                    dnew = defects(t, L, Theta, w.idx, w.ut, w.sums, w.gt);
                    accepted = dnew < dmax;
                }
            }
            if (accepted)
                break;
            step *= 0.5;
            r.halvings++;
        }
        if (!accepted)
            break; /* no descent left: rounding floor */
        if (final_step) {
            /* the extra step is kept only when it lowers the largest defect */
            if (!dnew)
                dnew = defects(t, L, Theta, w.idx, w.ut, w.sums, w.gt);
            if (dnew >= dmax)
                break;
        }
        memcpy(u, w.ut, sizeof(double) * (size_t)t->V);
        Ecur = Enew;
        scale = snew;
        dmax = defects(t, L, Theta, w.idx, u, w.sums, w.g);
        r.iterations++;
    }
    r.energy = Ecur;
    r.defect = dmax;
    r.converged = dmax <= o.defect_tol;
    r.degenerate_faces = count_degenerate(t, L, u, &r.first_degenerate);
    r.seconds = elsa_now() - t0;
    if (report)
        *report = r;
    ws_free(&w);
    if (rc)
        return rc;
    if (!r.converged)
        return elsa_error(ctx, ELSA_ENUMERIC, "conformal factors: no convergence after %d "
                          "Newton steps: largest angle defect %.3g > %.3g", r.iterations,
                          dmax, o.defect_tol);
    return ELSA_OK;
}
