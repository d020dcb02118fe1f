/* elsa embed: Levenberg-Marquardt polish of positions to target lengths,
 * optionally with the discrete shells' bending term. */
#include "embed/polish.h"

#include <math.h>
#include <string.h>

#include "linalg/spd.h"
#include "mesh/geometry.h"

/* One Gauss-Newton system: the sparse matrix and where each 3 x 3 block of
 * a vertex pair lives in its values. */
typedef struct polish_system {
    elsa_spd *spd;
    int64_t *eslot; /* E x 9: (3a+i, 3b+j) of edge (a, b) */
    int64_t *vslot; /* V x 9: (3v+i, 3v+j) */
} polish_system;

struct elsa_embed_polisher {
    const elsa_topology *t;
    polish_system plain; /* the pattern of the vertex adjacency */
    double *x0, *g, *step, *trial;
    double *wb;          /* E: bending weights w c_e of the current solve */
    const double *beta_target; /* E: the current solve's bending targets, or NULL */
};

elsa_embed_polish_options elsa_embed_polish_options_default(void)
{
    elsa_embed_polish_options o;
    memset(&o, 0, sizeof o);
    o.max_iterations = 30;
    o.stall_tol = 0.1;
    o.stall_window = 3;
    return o;
}

/* The four vertices of interior edge e: a -> b in face f1 with apex c, face
 * f2 with apex d. */
static void edge_quad(const elsa_topology *t, int32_t e, int32_t q[4])
{
    q[0] = t->edges[2 * e];
    q[1] = t->edges[2 * e + 1];
    for (int s = 0; s < 2; s++) {
        const int32_t *f = t->faces + 3 * t->edge_faces[2 * e + s];
        q[2 + s] = f[0] != q[0] && f[0] != q[1] ? f[0] : f[1] != q[0] && f[1] != q[1] ? f[1] : f[2];
    }
}

static void system_free(polish_system *s)
{
    elsa_spd_free(&s->spd);
    elsa_free(s->eslot);
    elsa_free(s->vslot);
    memset(s, 0, sizeof *s);
}

void elsa_embed_polisher_free(elsa_embed_polisher **p)
{
    if (!p || !*p)
        return;
    elsa_embed_polisher *q = *p;
    system_free(&q->plain);
    elsa_free(q->wb);
    elsa_free(q->x0);
    elsa_free(q->g);
    elsa_free(q->step);
    elsa_free(q->trial);
    elsa_free(q);
    *p = NULL;
}

/* Appends the 9 (row, col) pairs of the block of vertices u and v. */
static int64_t block_pairs(int32_t *pairs, int64_t k, int32_t u, int32_t v)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            pairs[2 * k] = 3 * u + i;
            pairs[2 * k + 1] = 3 * v + j;
            k++;
        }
    return k;
}

/* The pattern of the vertex adjacency in 3 x 3 blocks and its analysis. */
static int system_analyse(elsa_context *ctx, const elsa_topology *t, polish_system *s)
{
    int64_t npairs = 9 * ((int64_t)t->E + t->V);
    int32_t *pairs = elsa_malloc(ctx, (size_t)npairs * 2, sizeof *pairs);
    if (!pairs)
        return ELSA_ENOMEM;
    int64_t k = 0;
    for (int32_t e = 0; e < t->E; e++)
        k = block_pairs(pairs, k, t->edges[2 * e], t->edges[2 * e + 1]);
    for (int32_t v = 0; v < t->V; v++)
        k = block_pairs(pairs, k, v, v);
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, 3 * t->V, k, pairs, &cp, &ri);
    elsa_free(pairs);
    if (!rc)
        rc = elsa_spd_alloc_blocked(ctx, 3 * t->V, 3, cp, ri, &s->spd);
    elsa_free(cp);
    elsa_free(ri);
    return rc;
}

/* The slot tables of an analysed system. */
static int system_slots(elsa_context *ctx, const elsa_topology *t, polish_system *s)
{
    s->eslot = elsa_malloc(ctx, (size_t)t->E * 9, sizeof(int64_t));
    s->vslot = elsa_malloc(ctx, (size_t)t->V * 9, sizeof(int64_t));
    if (!s->eslot || !s->vslot)
        return ELSA_ENOMEM;
    for (int32_t e = 0; e < t->E; e++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                s->eslot[9 * e + 3 * i + j] =
                    elsa_spd_slot(s->spd, 3 * t->edges[2 * e] + i, 3 * t->edges[2 * e + 1] + j);
    for (int32_t v = 0; v < t->V; v++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                s->vslot[9 * v + 3 * i + j] = elsa_spd_slot(s->spd, 3 * v + i, 3 * v + j);
    return ELSA_OK;
}

static int system_alloc(elsa_context *ctx, const elsa_topology *t, polish_system *s)
{
    int rc = system_analyse(ctx, t, s);
    if (!rc)
        rc = system_slots(ctx, t, s);
    if (rc)
        system_free(s);
    return rc;
}

int elsa_embed_polisher_alloc(elsa_context *ctx, const elsa_topology *t, elsa_embed_polisher **out)
{
    elsa_embed_polisher *p = elsa_malloc(ctx, 1, sizeof *p);
    if (!p)
        return ELSA_ENOMEM;
    p->t = t;
    const size_t n = 3 * (size_t)t->V;
    int rc = system_alloc(ctx, t, &p->plain);
    if (!rc) {
        p->wb = elsa_malloc(ctx, (size_t)t->E, sizeof(double));
        p->x0 = elsa_malloc(ctx, n, sizeof(double));
        p->g = elsa_malloc(ctx, n, sizeof(double));
        p->step = elsa_malloc(ctx, n, sizeof(double));
        p->trial = elsa_malloc(ctx, n, sizeof(double));
        if (!p->wb || !p->x0 || !p->g || !p->step || !p->trial)
            rc = ELSA_ENOMEM;
    }
    if (rc) {
        elsa_embed_polisher_free(&p);
        return rc;
    }
    *out = p;
    return ELSA_OK;
}

/* Bending angle of interior edge e at X (DESIGN.md section 1) and, when g
 * is given, its gradient with respect to the positions of the edge's quad
 * q = (a, b, c, d) (edge_quad): the apexes move along their face normals,
 * dbeta/dx_c = -n1 |e| / (2 A1), dbeta/dx_d = -n2 |e| / (2 A2), and the edge
 * ends take the negated apex gradients in the proportions of the apexes'
 * feet on the edge (translations and rotations leave beta unchanged).
 * Returns 0 where a face is degenerate (no gradient). */
static int bend(const double *X, const int32_t q[4], double *beta, double g[4][3])
{
    const double *a = X + 3 * q[0], *b = X + 3 * q[1], *c = X + 3 * q[2], *d = X + 3 * q[3];
    double e[3], ac[3], ad[3], n1[3], n2[3];
    for (int i = 0; i < 3; i++) {
        e[i] = b[i] - a[i];
        ac[i] = c[i] - a[i];
        ad[i] = d[i] - a[i];
    }
    /* n1 = e x ac (face a b c), n2 = ad x e (face b a d) */
    n1[0] = e[1] * ac[2] - e[2] * ac[1];
    n1[1] = e[2] * ac[0] - e[0] * ac[2];
    n1[2] = e[0] * ac[1] - e[1] * ac[0];
    n2[0] = ad[1] * e[2] - ad[2] * e[1];
    n2[1] = ad[2] * e[0] - ad[0] * e[2];
    n2[2] = ad[0] * e[1] - ad[1] * e[0];
    double l2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2], l = sqrt(l2);
    double m1 = sqrt(n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2]); /* 2 A1 */
    double m2 = sqrt(n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]); /* 2 A2 */
    if (!(l > 0 && m1 > 1e-300 && m2 > 1e-300)) {
        *beta = 0;
        return 0;
    }
    double cr[3] = {n1[1] * n2[2] - n1[2] * n2[1], n1[2] * n2[0] - n1[0] * n2[2],
                    n1[0] * n2[1] - n1[1] * n2[0]};
    double sn = (cr[0] * e[0] + cr[1] * e[1] + cr[2] * e[2]) / l;
    double cs = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
    *beta = atan2(sn, cs);
    if (!g)
        return 1;
    double sc = (ac[0] * e[0] + ac[1] * e[1] + ac[2] * e[2]) / l2;
    double sd = (ad[0] * e[0] + ad[1] * e[1] + ad[2] * e[2]) / l2;
    for (int i = 0; i < 3; i++) {
        g[2][i] = -n1[i] * l / (m1 * m1);
        g[3][i] = -n2[i] * l / (m2 * m2);
        g[0][i] = -(1 - sc) * g[2][i] - (1 - sd) * g[3][i];
        g[1][i] = -sc * g[2][i] - sd * g[3][i];
    }
    return 1;
}

static int bending_on(const elsa_embed_polisher *p, int32_t e)
{
    return p->beta_target && p->wb[e] > 0 && isfinite(p->beta_target[e]);
}

/* The bending residual of edge e, sqrt(wb_e) times the angle's distance to
 * its target on the circle, with its gradient g (may be NULL) over quad q;
 * *ok is 0 where a face is degenerate (no gradient). */
static double bend_residual(const elsa_embed_polisher *p, const double *X, int32_t e,
                            double g[4][3], int32_t q[4], int *ok)
{
    edge_quad(p->t, e, q);
    double beta;
    *ok = bend(X, q, &beta, g);
    return sqrt(p->wb[e]) * remainder(beta - p->beta_target[e], 2 * M_PI);
}

/* f(x) with the proximal and bending terms; *maxr receives max_e |r_e|
 * (max_rel). */
static double objective(const elsa_embed_polisher *p, const double *L, const double *X, double prox,
                        double *maxr)
{
    const elsa_topology *t = p->t;
    double f = 0, m = 0;
    for (int32_t e = 0; e < t->E; e++) {
        const double *a = X + 3 * t->edges[2 * e], *b = X + 3 * t->edges[2 * e + 1];
        double d0 = b[0] - a[0], d1 = b[1] - a[1], d2 = b[2] - a[2];
        double r = (sqrt(d0 * d0 + d1 * d1 + d2 * d2) - L[e]) / L[e];
        f += r * r;
        m = fmax(m, fabs(r));
        if (bending_on(p, e)) {
            int32_t q[4];
            int ok;
            double rb = bend_residual(p, X, e, NULL, q, &ok);
            f += rb * rb;
        }
    }
    for (int32_t i = 0; i < 3 * t->V; i++)
        f += prox * (X[i] - p->x0[i]) * (X[i] - p->x0[i]);
    *maxr = m;
    return f;
}

/* Adds edge e's bending term (residual rb, gradient g over quad q, scaled
 * here by sqrt(wb_e)) to the gradient and, when A is given, to the matrix of
 * system s.  The matrix keeps the pattern of the vertex adjacency: the block
 * coupling the two apexes (not adjacent) is dropped and their diagonal
 * blocks doubled, which bounds g g^T from above (x^T M x = (g.x)^2 +
 * (g_c.x_c - g_d.x_d)^2), so the step is a damped Gauss-Newton step at the
 * factorization cost of the lengths alone. */
static void add_bending(elsa_embed_polisher *p, const polish_system *s, double *A,
                        const int32_t q[4], double rb, double scale, double g[4][3])
{
    for (int u = 0; u < 4; u++)
        for (int i = 0; i < 3; i++) {
            g[u][i] *= scale;
            p->g[3 * q[u] + i] += g[u][i] * rb;
        }
    if (!A)
        return;
    for (int u = 0; u < 4; u++) {
        double d = u >= 2 ? 2.0 : 1.0;
        for (int i = 0; i < 3; i++)
            for (int j = i; j < 3; j++)
                A[s->vslot[9 * q[u] + 3 * i + j]] += d * g[u][i] * g[u][j];
        for (int v = u + 1; v < 4; v++) {
            if (u == 2 && v == 3)
                continue;
            /* u < v other than the two apexes: an edge of the mesh */
            int lo = q[u] < q[v] ? u : v, hi = q[u] < q[v] ? v : u;
            const int64_t *slot = s->eslot + 9 * (int64_t)elsa_topology_edge(p->t, q[lo], q[hi]);
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    A[slot[3 * i + j]] += g[lo][i] * g[hi][j];
        }
    }
}

/* Adds edge e's length term at X to the gradient and, when A is given, to
 * the Gauss-Newton matrix of system s.  Returns the squared residual. */
static double add_length(elsa_embed_polisher *p, const polish_system *s, double *A, const double *L,
                         const double *X, int32_t e)
{
    const elsa_topology *t = p->t;
    int32_t va = t->edges[2 * e], vb = t->edges[2 * e + 1];
    const double *a = X + 3 * va, *b = X + 3 * vb;
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double r = (l - L[e]) / L[e];
    double u[3] = {0, 0, 0};
    if (l > 0)
        for (int i = 0; i < 3; i++)
            u[i] = d[i] / (l * L[e]); /* dr/dx_b; dr/dx_a = -u */
    for (int i = 0; i < 3; i++) {
        p->g[3 * vb + i] += u[i] * r;
        p->g[3 * va + i] -= u[i] * r;
    }
    for (int i = 0; A && i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double h = u[i] * u[j];
            A[s->eslot[9 * e + 3 * i + j]] -= h;
            if (j >= i) {
                A[s->vslot[9 * va + 3 * i + j]] += h;
                A[s->vslot[9 * vb + 3 * i + j]] += h;
            }
        }
    return r * r;
}

/* Gradient and, with matrix, the Gauss-Newton matrix of system s at X.
 * Returns f. */
static double linearise(elsa_embed_polisher *p, const polish_system *s, const double *L,
                        const double *X, double prox, int matrix)
{
    const elsa_topology *t = p->t;
    double *A = matrix ? elsa_spd_values(s->spd) : NULL;
    if (A)
        memset(A, 0, sizeof(double) * (size_t)elsa_spd_nnz(s->spd));
    memset(p->g, 0, sizeof(double) * 3 * (size_t)t->V);
    double f = 0;
    for (int32_t e = 0; e < t->E; e++) {
        f += add_length(p, s, A, L, X, e);
        if (bending_on(p, e)) {
            int32_t q[4];
            double g[4][3];
            int ok;
            double rb = bend_residual(p, X, e, g, q, &ok);
            f += rb * rb;
            if (ok)
                add_bending(p, s, A, q, rb, sqrt(p->wb[e]), g);
        }
    }
    for (int32_t v = 0; v < t->V; v++)
        for (int i = 0; i < 3; i++) {
            double dx = X[3 * v + i] - p->x0[3 * v + i];
            if (A)
                A[s->vslot[9 * v + 4 * i]] += prox;
            p->g[3 * v + i] += prox * dx;
            f += prox * dx * dx;
        }
    return f;
}

/* Bending weights w L_e^2 / (A1 + A2) of the target lengths (the discrete
 * shells' stiffness |e|^2 / A_e, dimensionless); 0 on boundary edges. */
static void bending_weights(elsa_embed_polisher *p, const double *L, double w)
{
    const elsa_topology *t = p->t;
    for (int32_t e = 0; e < t->E; e++) {
        p->wb[e] = 0;
        if (!elsa_topology_edge_interior(t, e))
            continue;
        double area = 0;
        for (int s = 0; s < 2; s++) {
            const int32_t *fe = t->face_edges + 3 * t->edge_faces[2 * e + s];
            area += elsa_triangle_area(L[fe[0]], L[fe[1]], L[fe[2]]);
        }
        p->wb[e] = area > 0 ? w * L[e] * L[e] / area : 0;
    }
}

static double dot(const double *a, const double *b, int32_t n)
{
    double s = 0;
    for (int32_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* The iteration's state. */
typedef struct lm_state {
    double f, mu, nu, maxr, dscale, prox;
    double hist[16];
} lm_state;

/* Whether to stop after an accepted step that lowered f by decrease. */
static int lm_done(const elsa_embed_polish_options *o, const lm_state *st, int iterations,
                   double decrease)
{
    int w = o->stall_window > 15 ? 15 : o->stall_window;
    return decrease <= 1e-15 * st->f || st->f < 1e-28 || st->maxr <= o->max_rel_target ||
           (w > 0 && iterations >= w && st->f > (1 - o->stall_tol) * st->hist[(iterations - w) % 16]);
}

/* Tries X - alpha step; keeps it when f decreases.  Returns the decrease
 * (<= 0 when rejected) and the gain ratio in *rho. */
static double lm_try(elsa_embed_polisher *p, const double *L, double *X, lm_state *st, double alpha,
                     double *rho)
{
    const int32_t n = 3 * p->t->V;
    for (int32_t i = 0; i < n; i++)
        p->trial[i] = X[i] - alpha * p->step[i];
    double maxr = 0, fn = objective(p, L, p->trial, st->prox, &maxr);
    /* the model's decrease for alpha = 1: step.g + mu |step|^2 (scaled) */
    double s2 = dot(p->step, p->step, n), pred = dot(p->step, p->g, n);
    pred = alpha * (2 - alpha) * pred + alpha * alpha * st->mu * st->dscale * s2;
    *rho = pred > 0 ? (st->f - fn) / pred : 0;
    if (!(fn < st->f))
        return 0;
    memcpy(X, p->trial, sizeof(double) * (size_t)n);
    double decrease = st->f - fn;
    st->f = fn;
    st->maxr = maxr;
    return decrease;
}

static int polish(elsa_context *ctx, elsa_embed_polisher *p, const double *L, const double *beta,
                  double *X, const elsa_embed_polish_options *opts,
                  elsa_embed_polish_report *report)
{
    const elsa_embed_polish_options o = opts ? *opts : elsa_embed_polish_options_default();
    const elsa_topology *t = p->t;
    p->beta_target = beta && o.bending > 0 ? beta : NULL;
    int rc = ELSA_OK;
    const polish_system *s = &p->plain;
    if (p->beta_target)
        bending_weights(p, L, o.bending);
    elsa_embed_polish_report rep = {0};
    double t0 = elsa_now(), Lbar = 0;
    for (int32_t e = 0; e < t->E; e++)
        Lbar += L[e];
    Lbar /= t->E;
    memcpy(p->x0, X, sizeof(double) * 3 * (size_t)t->V);
    lm_state st = {.mu = 1e-3, .nu = 2, .dscale = 1.0 / (Lbar * Lbar), .maxr = 1e300};
    st.prox = o.lambda / (Lbar * Lbar);
    st.f = linearise(p, s, L, X, st.prox, 1);
    st.hist[0] = rep.objective_initial = st.f;
    while (rep.iterations < o.max_iterations) {
        rc = elsa_spd_factor(ctx, s->spd, st.mu * st.dscale);
        rep.factorizations++;
        if (rc == ELSA_ENUMERIC) { /* not positive definite: more damping */
            elsa_context_clear(ctx);
            rc = ELSA_OK;
            st.mu *= 10;
            if (st.mu > 1e10)
                break;
            continue;
        }
        if (!rc)
            rc = elsa_spd_solve(ctx, s->spd, 1, p->g, p->step);
        if (rc)
            break;
        /* the full step, then up to two halvings (an evaluation each costs
         * far less than a factorization) before the damping grows */
        double rho = 0, decrease = 0;
        int halvings = 0;
        while ((decrease = lm_try(p, L, X, &st, ldexp(1.0, -halvings), &rho)) <= 0 &&
               halvings < 2)
            halvings++;
        if (decrease <= 0) {
            st.mu *= st.nu;
            st.nu *= 2;
            if (st.mu > 1e10)
                break;
            continue;
        }
        rep.iterations++;
        /* Nielsen's update on a full step's gain ratio; after a halved one
         * the damping grows */
        if (halvings == 0)
            st.mu = fmax(st.mu * fmax(1.0 / 3, 1 - pow(2 * rho - 1, 3)), 1e-12);
        else
            st.mu *= 2;
        st.nu = 2;
        st.f = linearise(p, s, L, X, st.prox, 1);
        st.hist[rep.iterations % 16] = st.f;
        if (lm_done(&o, &st, rep.iterations, decrease))
            break;
    }
    rep.objective = st.f;
    rep.seconds = elsa_now() - t0;
    if (report)
        *report = rep;
    return rc;
}

int elsa_embed_polish(elsa_context *ctx, elsa_embed_polisher *p, const double *L, double *X,
                      const elsa_embed_polish_options *opts, elsa_embed_polish_report *report)
{
    return polish(ctx, p, L, NULL, X, opts, report);
}

int elsa_embed_polish_shell(elsa_context *ctx, elsa_embed_polisher *p, const double *L,
                            const double *beta, double *X, const elsa_embed_polish_options *opts,
                            elsa_embed_polish_report *report)
{
    return polish(ctx, p, L, beta, X, opts, report);
}

double elsa_embed_polish_objective(elsa_embed_polisher *p, const double *L, const double *beta,
                                   const double *X, const elsa_embed_polish_options *opts)
{
    const double w = opts ? opts->bending : 0;
    p->beta_target = beta && w > 0 ? beta : NULL;
    if (p->beta_target)
        bending_weights(p, L, w);
    double maxr;
    return objective(p, L, X, 0, &maxr);
}
