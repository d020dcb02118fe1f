/* elsa embed: Gauss-Newton / Levenberg-Marquardt and L-BFGS solves of the
 * vertex-closure equations for bending angles. */
#include "embed/dihedral.h"

#include <math.h>
#include <string.h>

#include "embed/closure.h"
#include "embed/holonomy.h"
#include "linalg/spd.h"

#ifdef ELSA_HAVE_LBFGS
#include <lbfgs.h>
#endif

struct elsa_embed_dihedral_solver {
    const elsa_topology *t;
    elsa_embed_dihedral_options opts;
    int32_t n;          /* unknowns: interior edges */
    /* Residual blocks: one per interior vertex (3 residuals over its ring
     * edges), then one per loop (6 residuals over the loop's edges). */
    int32_t nvert;      /* interior vertices */
    int32_t nblk;       /* nvert + loops->n */
    elsa_embed_loops *loops; /* non-contractible loops (embed/holonomy.h) */
    int32_t *var;       /* E: variable of edge, -1 on the boundary */
    int32_t *edge_of;   /* n: edge of variable */
    int32_t *verts;     /* nvert interior vertices */
    int64_t *vstart;    /* nblk + 1: offsets of each block's variables in bvar */
    int32_t *bvar;      /* the variables of every block */
    int64_t *sstart;    /* nblk + 1: offsets of each block's k x k slot table */
    int32_t *slot;      /* value index of (var_i, var_j) for each block */
    int32_t *diag;      /* n: value index of each diagonal entry */
    double *J, *r;      /* Jacobian blocks (k x 3 or k x 6) and residuals */
    double *g, *step, *x, *trial;  /* n-vectors; x, trial are full E-vectors */
    const double *L;    /* target lengths of the current solve (loops) */
    double h;           /* their mean: the loops' translation scale */
    elsa_spd *spd;
};

static int32_t blk_size(const elsa_embed_dihedral_solver *s, int32_t q)
{
    return (int32_t)(s->vstart[q + 1] - s->vstart[q]);
}

static int blk_nres(const elsa_embed_dihedral_solver *s, int32_t q)
{
    return q < s->nvert ? 3 : 6;
}

/* Offset of block q's residuals (and, times the block sizes, of J). */
static int64_t blk_roff(const elsa_embed_dihedral_solver *s, int32_t q)
{
    return q < s->nvert ? 3 * (int64_t)q : 3 * (int64_t)s->nvert + 6 * (int64_t)(q - s->nvert);
}

static int64_t blk_joff(const elsa_embed_dihedral_solver *s, int32_t q)
{
    return q < s->nvert ? 3 * s->vstart[q]
                        : 3 * s->vstart[s->nvert] + 6 * (s->vstart[q] - s->vstart[s->nvert]);
}

/* Residual of block q at angles x; J (k x nres) when non-NULL. */
static double blk_residual(const elsa_embed_dihedral_solver *s, const double *theta,
                           const double *x, int32_t q, double *r, double *J)
{
    if (q < s->nvert)
        return elsa_embed_closure_residual(s->t, theta, x, s->verts[q], r, J);
    return elsa_embed_holonomy_residual(s->t, s->loops, q - s->nvert, s->L, x, s->h, r, J);
}

#define STALL_WINDOW_MAX 64

static const char *const stop_names[] = {"energy", "step", "stall", "iterations", "time", "failed"};

const char *elsa_embed_stop_reason_name(int stop)
{
    return stop >= 0 && stop <= ELSA_STOP_FAILED ? stop_names[stop] : "unknown";
}

elsa_embed_dihedral_options elsa_embed_dihedral_options_default(void)
{
    elsa_embed_dihedral_options o = {0};
    o.method = ELSA_DIHEDRAL_GAUSS_NEWTON;
    o.max_iterations = 100;
    o.energy_tol = 1e-24;
    o.step_tol = 1e-13;
    o.stall_tol = 0.2;
    o.stall_window = 5;
    o.max_seconds = 0;
    o.lbfgs_memory = 10;
    o.initial_damping = 1e-3;
    o.max_chord = 3;
    o.chord_ratio = 0.5;
    o.backtracks = 2;
    return o;
}

void elsa_embed_dihedral_solver_free(elsa_embed_dihedral_solver **s)
{
    if (!s || !*s)
        return;
    elsa_embed_dihedral_solver *p = *s;
    elsa_free(p->var);
    elsa_free(p->edge_of);
    elsa_free(p->verts);
    elsa_free(p->vstart);
    elsa_free(p->bvar);
    elsa_embed_loops_free(&p->loops);
    elsa_free(p->sstart);
    elsa_free(p->slot);
    elsa_free(p->diag);
    elsa_free(p->J);
    elsa_free(p->r);
    elsa_free(p->g);
    elsa_free(p->step);
    elsa_free(p->x);
    elsa_free(p->trial);
    elsa_spd_free(&p->spd);
    elsa_free(p);
    *s = NULL;
}

void elsa_embed_dihedral_solver_set_options(elsa_embed_dihedral_solver *s,
                                            const elsa_embed_dihedral_options *opts)
{
    s->opts = opts ? *opts : elsa_embed_dihedral_options_default();
}

int32_t elsa_embed_dihedral_solver_unknowns(const elsa_embed_dihedral_solver *s)
{
    return s->n;
}

int32_t elsa_embed_dihedral_solver_residuals(const elsa_embed_dihedral_solver *s)
{
    return (int32_t)blk_roff(s, s->nblk);
}

int32_t elsa_embed_dihedral_solver_loops(const elsa_embed_dihedral_solver *s)
{
    return s->loops->n;
}

int64_t elsa_embed_dihedral_solver_factor_nnz(const elsa_embed_dihedral_solver *s)
{
    return s->spd ? elsa_spd_factor_nnz(s->spd) : 0;
}

double elsa_embed_dihedral_solver_factor_flops(const elsa_embed_dihedral_solver *s)
{
    return s->spd ? elsa_spd_factor_flops(s->spd) : 0;
}

/* Variables, interior vertices, loops and the blocks' variable lists. */
static int build_maps(elsa_context *ctx, elsa_embed_dihedral_solver *s)
{
    const elsa_topology *t = s->t;
    int rc = elsa_embed_loops_alloc(ctx, t, &s->loops);
    if (rc)
        return rc;
    s->var = elsa_malloc(ctx, (size_t)t->E, sizeof(int32_t));
    s->edge_of = elsa_malloc(ctx, (size_t)t->E, sizeof(int32_t));
    s->verts = elsa_malloc(ctx, (size_t)t->V, sizeof(int32_t));
    s->vstart = elsa_malloc(ctx, (size_t)t->V + (size_t)s->loops->n + 1, sizeof(int64_t));
    s->sstart = elsa_malloc(ctx, (size_t)t->V + (size_t)s->loops->n + 1, sizeof(int64_t));
    if (!s->var || !s->edge_of || !s->verts || !s->vstart || !s->sstart)
        return ELSA_ENOMEM;
    for (int32_t e = 0; e < t->E; e++) {
        s->var[e] = elsa_topology_edge_interior(t, e) ? s->n : -1;
        if (s->var[e] >= 0)
            s->edge_of[s->n++] = e;
    }
    s->vstart[0] = s->sstart[0] = 0;
    for (int32_t v = 0; v < t->V; v++)
        if (!t->vertex_boundary[v]) {
            int64_t k = elsa_topology_degree(t, v);
            s->verts[s->nvert] = v;
            s->vstart[s->nvert + 1] = s->vstart[s->nvert] + k;
            s->sstart[s->nvert + 1] = s->sstart[s->nvert] + k * k;
            s->nvert++;
        }
    s->nblk = s->nvert + s->loops->n;
    for (int32_t l = 0; l < s->loops->n; l++) {
        int32_t q = s->nvert + l;
        int64_t k = s->loops->start[l + 1] - s->loops->start[l];
        s->vstart[q + 1] = s->vstart[q] + k;
        s->sstart[q + 1] = s->sstart[q] + k * k;
    }
    if (s->n == 0 || s->nvert == 0)
        return elsa_error(ctx, ELSA_EINPUT,
                          "the mesh has no interior %s: there are no bending angles to solve for",
                          s->n == 0 ? "edge" : "vertex");
    s->bvar = elsa_malloc(ctx, (size_t)s->vstart[s->nblk], sizeof(int32_t));
    if (!s->bvar)
        return ELSA_ENOMEM;
    for (int32_t q = 0; q < s->nvert; q++) {
        int32_t v = s->verts[q], s0 = t->ring_start[v];
        for (int32_t i = 0; i < blk_size(s, q); i++)
            s->bvar[s->vstart[q] + i] = s->var[t->ring_edge[s0 + i]];
    }
    for (int32_t l = 0; l < s->loops->n; l++)
        for (int32_t i = s->loops->start[l]; i < s->loops->start[l + 1]; i++)
            s->bvar[s->vstart[s->nvert] + i] = s->var[s->loops->edge[i]];
    return ELSA_OK;
}

/* The pattern of J^T J (variables sharing a block: edges sharing an
 * interior vertex, and the edges of each loop), its analysis and the slot
 * table mapping each block entry to a value index. */
static int build_system(elsa_context *ctx, elsa_embed_dihedral_solver *s)
{
    int64_t npairs = 0;
    for (int32_t q = 0; q < s->nblk; q++) {
        int64_t k = blk_size(s, q);
        npairs += k * (k + 1) / 2;
    }
    int32_t *pairs = elsa_malloc(ctx, (size_t)npairs * 2, sizeof *pairs);
    if (!pairs)
        return ELSA_ENOMEM;
    int64_t p = 0;
    for (int32_t q = 0; q < s->nblk; q++) {
        const int32_t *bv = s->bvar + s->vstart[q], k = blk_size(s, q);
        for (int32_t i = 0; i < k; i++)
            for (int32_t j = i; j < k; j++) {
                pairs[2 * p] = bv[i];
                pairs[2 * p + 1] = bv[j];
                p++;
            }
    }
    int32_t *cp = NULL, *ri = NULL;
    int rc = elsa_spd_pattern(ctx, s->n, npairs, pairs, &cp, &ri);
    elsa_free(pairs);
    if (!rc)
        rc = elsa_spd_alloc(ctx, s->n, cp, ri, &s->spd);
    elsa_free(cp);
    elsa_free(ri);
    if (rc)
        return rc;
    s->slot = elsa_malloc(ctx, (size_t)s->sstart[s->nblk], sizeof(int32_t));
    s->diag = elsa_malloc(ctx, (size_t)s->n, sizeof(int32_t));
    if (!s->slot || !s->diag)
        return ELSA_ENOMEM;
    for (int32_t q = 0; q < s->nblk; q++) {
        const int32_t *bv = s->bvar + s->vstart[q], k = blk_size(s, q);
        int32_t *sl = s->slot + s->sstart[q];
        for (int32_t i = 0; i < k; i++)
            for (int32_t j = 0; j < k; j++)
                sl[i * k + j] = (int32_t)elsa_spd_slot(s->spd, bv[i], bv[j]);
    }
    for (int32_t i = 0; i < s->n; i++)
        s->diag[i] = (int32_t)elsa_spd_slot(s->spd, i, i);
    return ELSA_OK;
}

int elsa_embed_dihedral_solver_alloc(elsa_context *ctx, const elsa_topology *t,
                                     const elsa_embed_dihedral_options *opts,
                                     elsa_embed_dihedral_solver **out)
{
    elsa_embed_dihedral_solver *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return ELSA_ENOMEM;
    s->t = t;
    elsa_embed_dihedral_solver_set_options(s, opts);
    int rc = build_maps(ctx, s);
    if (!rc)
        rc = build_system(ctx, s);
    if (!rc) {
        s->J = elsa_malloc(ctx, (size_t)blk_joff(s, s->nblk), sizeof(double));
        s->r = elsa_malloc(ctx, (size_t)blk_roff(s, s->nblk), sizeof(double));
        s->g = elsa_malloc(ctx, (size_t)s->n, sizeof(double));
        s->step = elsa_malloc(ctx, (size_t)s->n, sizeof(double));
        s->x = elsa_malloc(ctx, (size_t)t->E, sizeof(double));
        s->trial = elsa_malloc(ctx, (size_t)t->E, sizeof(double));
        if (!s->J || !s->r || !s->g || !s->step || !s->x || !s->trial)
            rc = ELSA_ENOMEM;
    }
    if (rc) {
        elsa_embed_dihedral_solver_free(&s);
        return rc;
    }
    *out = s;
    return ELSA_OK;
}

/* Energy only, at full-length angle vector x: blocks [q0, q1). */
static double energy_range(const elsa_embed_dihedral_solver *s, const double *theta,
                           const double *x, int32_t q0, int32_t q1)
{
    double E = 0, r[6];
    for (int32_t q = q0; q < q1; q++)
        E += blk_residual(s, theta, x, q, r, NULL);
    return E;
}

static double energy_at(const elsa_embed_dihedral_solver *s, const double *theta, const double *x)
{
    return energy_range(s, theta, x, 0, s->nblk);
}

/* Residuals, Jacobian blocks and the gradient g = J^T r at s->x. */
static double linearise(elsa_embed_dihedral_solver *s, const double *theta)
{
    double E = 0;
    memset(s->g, 0, sizeof(double) * (size_t)s->n);
    for (int32_t q = 0; q < s->nblk; q++) {
        const int32_t *bv = s->bvar + s->vstart[q], k = blk_size(s, q);
        const int nr = blk_nres(s, q);
        double *J = s->J + blk_joff(s, q), *r = s->r + blk_roff(s, q);
        E += blk_residual(s, theta, s->x, q, r, J);
        for (int32_t i = 0; i < k; i++) {
            double gi = 0;
            for (int c = 0; c < nr; c++)
                gi += J[nr * i + c] * r[c];
            s->g[bv[i]] += gi;
        }
    }
    return E;
}

/* Values of J^T J from the blocks. */
static void assemble(elsa_embed_dihedral_solver *s)
{
    double *A = elsa_spd_values(s->spd);
    memset(A, 0, sizeof(double) * (size_t)elsa_spd_nnz(s->spd));
    for (int32_t q = 0; q < s->nblk; q++) {
        const int32_t k = blk_size(s, q);
        const int nr = blk_nres(s, q);
        const double *J = s->J + blk_joff(s, q);
        const int32_t *sl = s->slot + s->sstart[q];
        for (int32_t i = 0; i < k; i++)
            for (int32_t j = i; j < k; j++) {
                double h = 0;
                for (int c = 0; c < nr; c++)
                    h += J[nr * i + c] * J[nr * j + c];
                A[sl[i * k + j]] += h; /* (i, j) and (j, i) share one upper slot */
            }
    }
}

/* |J d|^2 for a step d in variables. */
static double model_curvature(const elsa_embed_dihedral_solver *s, const double *d)
{
    double c = 0;
    for (int32_t q = 0; q < s->nblk; q++) {
        const int32_t *bv = s->bvar + s->vstart[q], k = blk_size(s, q);
        const int nr = blk_nres(s, q);
        const double *J = s->J + blk_joff(s, q);
        double y[6] = {0, 0, 0, 0, 0, 0};
        for (int32_t i = 0; i < k; i++)
            for (int cc = 0; cc < nr; cc++)
                y[cc] += J[nr * i + cc] * d[bv[i]];
        for (int cc = 0; cc < nr; cc++)
            c += y[cc] * y[cc];
    }
    return c;
}

static void note_thresholds(elsa_embed_dihedral_report *rep, double E, double elapsed)
{
    for (int k = 0; k < ELSA_DECADES; k++)
        if (rep->time_to[k] < 0 && E <= pow(10.0, -k))
            rep->time_to[k] = elapsed;
    if (E <= 1e-6 && rep->time_to_1e6 < 0)
        rep->time_to_1e6 = elapsed;
    if (E <= 1e-12 && rep->time_to_1e12 < 0)
        rep->time_to_1e12 = elapsed;
}

static int solve_gauss_newton(elsa_context *ctx, elsa_embed_dihedral_solver *s, const double *theta,
                              elsa_embed_dihedral_report *rep, double t0)
{
    const elsa_embed_dihedral_options *o = &s->opts;
    double E = linearise(s, theta);
    rep->energy_initial = E;
    rep->evaluations = 1;
    note_thresholds(rep, E, elsa_now() - t0);
    assemble(s);
    double *A = elsa_spd_values(s->spd), dmax = 0;
    for (int32_t i = 0; i < s->n; i++)
        dmax = fmax(dmax, A[s->diag[i]]);
    /* The damping's floor, near the rounding level of J^T J: on nearly flexible
     * meshes J has singular values of 1e-7 of its largest and more, and a floor
     * of 1e-12 left steps truncated along them (the horse from 1e-3 rad: the
     * model exact, 10% gained per step, stalled at 6e-19; with 1e-16, 1e-25
     * in 28 steps).  A factorization that fails there damps more (below). */
    const double mu_min = 1e-16 * fmax(dmax, 1e-300);
    /* Start well damped: on near-flexible meshes undamped Gauss-Newton steps
     * run far along the soft directions and end in another basin. */
    double mu = fmax(mu_min, o->initial_damping * dmax), nu = 2;
    double hist[STALL_WINDOW_MAX];
    hist[0] = E;
    /* chord: steps taken with the factorization of an earlier iterate (the
     * gradient is fresh); near-singular solutions converge only linearly,
     * and there a solve costs a fraction of a factorization */
    int factored = 0, chord = 0;
    rep->stop = ELSA_STOP_ITERATIONS;
    while (rep->iterations < o->max_iterations) {
        if (E <= o->energy_tol) {
            rep->stop = ELSA_STOP_ENERGY;
            break;
        }
        if (o->max_seconds > 0 && elsa_now() - t0 > o->max_seconds) {
            rep->stop = ELSA_STOP_TIME;
            break;
        }
        int rc;
        if (!factored) {
            rc = elsa_spd_factor(ctx, s->spd, mu);
            rep->factorizations++;
            if (rc == ELSA_ENUMERIC) { /* not positive definite: damp more */
                elsa_context_clear(ctx);
                mu = fmax(10 * mu, 1e-9 * dmax);
                if (mu > 1e6 * dmax) {
                    rep->stop = ELSA_STOP_FAILED;
                    break;
                }
                continue;
            }
            if (rc)
                return rc;
            factored = 1;
            chord = 0;
        }
        rc = elsa_spd_solve(ctx, s->spd, 1, s->g, s->step);
        if (rc)
            return rc;
        double gd = 0, smax = 0;
        for (int32_t i = 0; i < s->n; i++) {
            s->step[i] = -s->step[i];
            gd += s->g[i] * s->step[i];
            smax = fmax(smax, fabs(s->step[i]));
        }
        memcpy(s->trial, s->x, sizeof(double) * (size_t)s->t->E);
        for (int32_t i = 0; i < s->n; i++)
            s->trial[s->edge_of[i]] += s->step[i];
        double En = energy_at(s, theta, s->trial);
        rep->evaluations++;
        double pred = -(2 * gd + model_curvature(s, s->step));
        double rho = pred > 0 ? (E - En) / pred : -1;
        int accept = chord ? En < o->chord_ratio * E : En < E && rho > 0;
        /* A rejected step is halved before the damping grows: an energy
         * evaluation costs a twentieth of a factorization, and early on the
         * damped direction is good while its length is not. */
        int backtracked = 0;
        for (int b = 1; !accept && !chord && b <= o->backtracks; b++) {
            double a = ldexp(1.0, -b);
            for (int32_t i = 0; i < s->n; i++)
                s->trial[s->edge_of[i]] -= a * s->step[i]; /* x + a step */
            En = energy_at(s, theta, s->trial);
            rep->evaluations++;
            accept = En < E + 1e-4 * a * gd; /* sufficient decrease (gd < 0) */
            if (accept) {
                backtracked = 1;
                smax *= a;
            }
        }
        if (accept) {
            double decrease = E - En;
            memcpy(s->x, s->trial, sizeof(double) * (size_t)s->t->E);
            rep->iterations++;
            E = linearise(s, theta);
            note_thresholds(rep, E, elsa_now() - t0);
            if (backtracked) { /* the model was too long: damp as after a rejection */
                rep->halvings++;
                mu *= nu;
                nu *= 2;
                rho = 0; /* and factor afresh at the new point */
            } else if (!chord) {
                double f = 1 - pow(2 * rho - 1, 3);
                /* Nielsen's update, faster when the model is excellent */
                mu = fmax(mu_min, mu * (rho > 0.9 ? 0.1 : fmax(1.0 / 3.0, f)));
                nu = 2;
            }
            if (E <= o->energy_tol) {
                rep->stop = ELSA_STOP_ENERGY;
                break;
            }
            if (smax <= o->step_tol) {
                rep->stop = ELSA_STOP_STEP;
                break;
            }
            /* Stall: the energy fell by less than stall_tol over the last
             * stall_window accepted steps (a least-squares compromise
             * reached, or a crawl that no longer pays). */
            hist[rep->iterations % STALL_WINDOW_MAX] = E;
            int w = o->stall_window < STALL_WINDOW_MAX ? o->stall_window : STALL_WINDOW_MAX - 1;
            if (decrease <= 1e-15 * (E + decrease) ||
                (w > 0 && rep->iterations >= w &&
                 E > (1 - o->stall_tol) * hist[(rep->iterations - w) % STALL_WINDOW_MAX])) {
                rep->stop = ELSA_STOP_STALL;
                break;
            }
            /* the next step reuses this factorization while that pays */
            if (chord < o->max_chord && rho > 0.5) {
                chord++;
            } else {
                assemble(s);
                factored = 0;
            }
        } else if (chord) { /* the stale factorization no longer pays */
            assemble(s);
            factored = 0;
        } else {
            if (smax <= o->step_tol) { /* no progress possible at this precision */
                rep->stop = ELSA_STOP_STEP;
                break;
            }
            mu *= nu;
            nu *= 2;
            factored = 0;
            if (mu > 1e8 * dmax) {
                rep->stop = ELSA_STOP_FAILED;
                break;
            }
        }
    }
    rep->energy = E;
    rep->mu = mu;
    return ELSA_OK;
}

#ifdef ELSA_HAVE_LBFGS
typedef struct lbfgs_state {
    elsa_embed_dihedral_solver *s;
    const double *theta;
    elsa_embed_dihedral_report *rep;
    double t0;
    double best;
} lbfgs_state;

static lbfgsfloatval_t lbfgs_evaluate(void *inst, const lbfgsfloatval_t *x, lbfgsfloatval_t *g,
                                      const int n, const lbfgsfloatval_t step)
{
    (void)step;
    lbfgs_state *st = inst;
    elsa_embed_dihedral_solver *s = st->s;
    for (int32_t i = 0; i < s->n; i++)
        s->x[s->edge_of[i]] = x[i];
    double E = linearise(s, st->theta);
    for (int32_t i = 0; i < s->n; i++)
        g[i] = 2 * s->g[i]; /* dE/dbeta = 2 J^T r */
    for (int i = s->n; i < n; i++)
        g[i] = 0; /* padding */
    st->rep->evaluations++;
    if (E < st->best) {
        st->best = E;
        note_thresholds(st->rep, E, elsa_now() - st->t0);
    }
    return E;
}

static int lbfgs_progress(void *inst, const lbfgsfloatval_t *x, const lbfgsfloatval_t *g,
                          const lbfgsfloatval_t fx, const lbfgsfloatval_t xnorm,
                          const lbfgsfloatval_t gnorm, const lbfgsfloatval_t step, int n, int k,
                          int ls)
{
    (void)x, (void)g, (void)xnorm, (void)gnorm, (void)step, (void)n, (void)ls;
    lbfgs_state *st = inst;
    st->rep->iterations = k;
    if (fx <= st->s->opts.energy_tol) {
        st->rep->stop = ELSA_STOP_ENERGY;
        return 1;
    }
    if (st->s->opts.max_seconds > 0 && elsa_now() - st->t0 > st->s->opts.max_seconds) {
        st->rep->stop = ELSA_STOP_TIME;
        return 1;
    }
    return 0;
}

static int solve_lbfgs(elsa_context *ctx, elsa_embed_dihedral_solver *s, const double *theta,
                       elsa_embed_dihedral_report *rep, double t0)
{
    int npad = (s->n + 15) / 16 * 16; /* liblbfgs' SSE code wants multiples of 16 */
    lbfgsfloatval_t *x = lbfgs_malloc(npad);
    if (!x)
        return elsa_error(ctx, ELSA_ENOMEM, "out of memory for L-BFGS");
    for (int i = 0; i < npad; i++)
        x[i] = i < s->n ? s->x[s->edge_of[i]] : 0;
    rep->energy_initial = energy_at(s, theta, s->x);
    note_thresholds(rep, rep->energy_initial, elsa_now() - t0);
    lbfgs_parameter_t param;
    lbfgs_parameter_init(&param);
    param.m = s->opts.lbfgs_memory > 0 ? s->opts.lbfgs_memory : 10;
    param.max_iterations = 50 * s->opts.max_iterations;
    param.epsilon = 1e-14;
    param.delta = 1e-12;
    param.past = 10;
    param.max_linesearch = 40;
    lbfgs_state st = {s, theta, rep, t0, INFINITY};
    lbfgsfloatval_t fx = 0;
    rep->stop = ELSA_STOP_ITERATIONS;
    int ret = lbfgs(npad, x, &fx, lbfgs_evaluate, lbfgs_progress, &st, &param);
    for (int32_t i = 0; i < s->n; i++)
        s->x[s->edge_of[i]] = x[i];
    lbfgs_free(x);
    rep->energy = energy_at(s, theta, s->x);
    if (rep->stop == ELSA_STOP_ITERATIONS) {
        if (ret == LBFGS_SUCCESS || ret == LBFGS_STOP)
            rep->stop = ELSA_STOP_STALL;
        else if (ret == LBFGSERR_MAXIMUMITERATION)
            rep->stop = ELSA_STOP_ITERATIONS;
        else if (ret == LBFGS_ALREADY_MINIMIZED)
            rep->stop = ELSA_STOP_STEP;
        else
            rep->stop = rep->energy <= 1e-12 ? ELSA_STOP_STALL : ELSA_STOP_FAILED;
    }
    return ELSA_OK;
}
#endif

int elsa_embed_dihedral_solve(elsa_context *ctx, elsa_embed_dihedral_solver *s, const double *L,
                              const double *theta, double *beta, elsa_embed_dihedral_report *report)
{
    const elsa_topology *t = s->t;
    if (s->loops->n > 0 && !L)
        return elsa_error(ctx, ELSA_EUSAGE, "dihedral solve: the mesh has %d holonomy loops, "
                          "which need the target lengths", s->loops->n);
    s->L = L;
    s->h = L ? elsa_embed_holonomy_scale(t, L) : 1.0;
    elsa_embed_dihedral_report rep = {0};
    rep.time_to_1e6 = rep.time_to_1e12 = -1;
    for (int k = 0; k < ELSA_DECADES; k++)
        rep.time_to[k] = -1;
    double t0 = elsa_now();
    for (int32_t e = 0; e < t->E; e++)
        s->x[e] = (s->var[e] >= 0 && isfinite(beta[e])) ? beta[e] : 0.0;
    int rc;
    if (s->opts.method == ELSA_DIHEDRAL_LBFGS) {
#ifdef ELSA_HAVE_LBFGS
        rc = solve_lbfgs(ctx, s, theta, &rep, t0);
#else
        rc = elsa_error(ctx, ELSA_EUSAGE, "this elsa was built without liblbfgs");
#endif
    } else {
        rc = solve_gauss_newton(ctx, s, theta, &rep, t0);
    }
    rep.seconds = elsa_now() - t0;
    rep.loops = s->loops->n;
    rep.holonomy = energy_range(s, theta, s->x, s->nvert, s->nblk);
    rep.converged = rep.stop == ELSA_STOP_ENERGY || rep.stop == ELSA_STOP_STEP ||
                    rep.stop == ELSA_STOP_STALL;
    for (int32_t e = 0; e < t->E; e++) /* wrap into (-pi, pi] */
        beta[e] = s->var[e] < 0 ? NAN : remainder(s->x[e], 2 * M_PI);
    for (int32_t e = 0; e < t->E; e++)
        if (s->var[e] >= 0 && beta[e] <= -M_PI)
            beta[e] += 2 * M_PI;
    if (report)
        *report = rep;
    return rc;
}
