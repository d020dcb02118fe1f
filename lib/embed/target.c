/* elsa embed: statistical targets -- start, solve, compromise, score. */
#include "embed/target.h"

#include <math.h>
#include <string.h>

#include "embed/closure.h"
#include "embed/embedder_internal.h"
#include "mesh/geometry.h"
#include "mesh/rigid.h"

elsa_embed_target_options elsa_embed_target_options_default(void)
{
    elsa_embed_target_options o;
    memset(&o, 0, sizeof o);
    o.outside_margin = ELSA_OUTSIDE_MARGIN;
    o.outside_max = 0.02;
    o.probe_iterations = 5;
    o.shell_weight = 1e-3;
    o.shell_weight_min = 1e-4;
    o.shell_weight_max = 1e-1;
    o.shell_iterations = 8;
    o.intersections = 1;
    return o;
}

/* A candidate result: where its positions are and how it scores. */
typedef struct candidate {
    double *X;             /* V x 3 (one of the embedder's buffers) */
    double rms_edge, max_rel, outside;
    int32_t outside_edges;
    int64_t intersections; /* -1: not counted */
    int plausible;
    int valid;
} candidate;

static int work_buffers(elsa_context *ctx, elsa_embed_plan *emb)
{
    const elsa_topology *t = emb->t;
    if (!emb->X2)
        emb->X2 = elsa_malloc(ctx, 3 * (size_t)t->V, sizeof(double));
    if (!emb->X3)
        emb->X3 = elsa_malloc(ctx, 3 * (size_t)t->V, sizeof(double));
    if (!emb->X4)
        emb->X4 = elsa_malloc(ctx, 3 * (size_t)t->V, sizeof(double));
    if (!emb->beta2)
        emb->beta2 = elsa_malloc(ctx, (size_t)t->E, sizeof(double));
    if (!emb->X2 || !emb->X3 || !emb->X4 || !emb->beta2)
        return ELSA_ENOMEM;
    if (!emb->polisher)
        return elsa_embed_polisher_alloc(ctx, t, &emb->polisher);
    return ELSA_OK;
}

/* Measures c (its positions in c->X) against T: lengths, outside,
 * self-intersections, plausibility. */
static int measure(elsa_context *ctx, elsa_embed_plan *emb, const elsa_embed_target *T,
                   const elsa_embed_target_options *o, candidate *c)
{
    const elsa_topology *t = emb->t;
    double rms;
    elsa_embed_length_errors(t, c->X, T->L, &rms, &c->max_rel, &c->rms_edge, NULL);
    c->outside = 0;
    c->outside_edges = 0;
    if (T->range) {
        elsa_mesh_bending_angles(t, c->X, emb->beta2);
        c->outside = elsa_embed_bending_range_outside(T->range, emb->beta2, o->outside_margin,
                                                      &c->outside_edges, NULL);
    }
    c->intersections = -1;
    if (o->intersections) {
        int rc = emb->intersector ? ELSA_OK
                                  : elsa_intersector_alloc(ctx, t, &emb->intersector);
        elsa_intersect_report ir;
        if (!rc)
            rc = elsa_intersector_self_intersections(ctx, emb->intersector, c->X, NULL, &ir);
        if (rc == ELSA_EINPUT) { /* a coordinate out of range: damage, not an error */
            elsa_context_clear(ctx);
            ir.pairs = INT64_MAX;
            rc = ELSA_OK;
        }
        if (rc)
            return rc;
        c->intersections = ir.pairs;
    }
    c->plausible = c->outside <= o->outside_max &&
                   !(T->example_intersections >= 0 && c->intersections > T->example_intersections);
    c->valid = isfinite(c->rms_edge);
    return ELSA_OK;
}

/* The stated score: 1 when a is better than b. */
static int better(const candidate *a, const candidate *b, const elsa_embed_target *T)
{
    if (!b->valid)
        return a->valid;
    if (!a->valid)
        return 0;
    if (a->plausible != b->plausible)
        return a->plausible;
    if (!a->plausible) {
        int64_t base = T->example_intersections > 0 ? T->example_intersections : 0;
        int64_t na = a->intersections > base ? a->intersections - base : 0;
        int64_t nb = b->intersections > base ? b->intersections - base : 0;
        if (na != nb)
            return na < nb;
        if (a->outside != b->outside)
            return a->outside < b->outside;
    }
    return a->rms_edge < b->rms_edge;
}

/* The start whose angles come nearest to closing at the target corners:
 * its index (-1: the target's own angles) and angles copied to beta. */
static int choose_start(elsa_embed_plan *emb, const elsa_embed_target *T, double *beta,
                        double *energy)
{
    const elsa_topology *t = emb->t;
    int best = -2;
    double Ebest = INFINITY;
    if (T->beta) {
        Ebest = elsa_embed_closure_energy(t, emb->theta, T->beta, NULL);
        best = -1;
    }
    for (int32_t k = 0; k < T->n_starts; k++) {
        const elsa_embed_start *s = T->starts + k;
        const double *b = s->beta;
        if (!b) {
            elsa_mesh_bending_angles(t, s->X, emb->beta2);
            b = emb->beta2;
        }
        double Ek = elsa_embed_closure_energy(t, emb->theta, b, NULL);
        if (Ek < Ebest || best == -2) {
            Ebest = Ek;
            best = k;
            memcpy(beta, b, sizeof(double) * (size_t)t->E);
        }
    }
    if (best == -1)
        memcpy(beta, T->beta, sizeof(double) * (size_t)t->E);
    else if (best == -2) /* no angles at all: the reference's, else flat */
        for (int32_t e = 0; e < t->E; e++)
            beta[e] = 0;
    *energy = Ebest;
    return best;
}

/* Energies at or below this after the probe are taken for closing: the solve
 * goes on to its own end (a compromise stalls orders of magnitude higher). */
#define PROBE_CLOSING_ENERGY 1e-6

/* The dihedral solve from beta: probe_iterations steps; then, when the
 * energy is below PROBE_CLOSING_ENERGY or still falls tenfold per step, on
 * to the embedder's own budget and stopping rules. */
static int probe_solve(elsa_context *ctx, elsa_embed_plan *emb, const elsa_embed_target *T,
                       const elsa_embed_target_options *o, double *beta,
                       elsa_embed_dihedral_report *rep)
{
    elsa_embed_dihedral_options d = emb->opts.dihedral;
    const int budget = d.max_iterations;
    if (d.method != ELSA_DIHEDRAL_GAUSS_NEWTON) /* L-BFGS: its own budget, no probe */
        return elsa_embed_dihedral_solve(ctx, emb->dihedral, T->L, emb->theta, beta, rep);
    d.max_iterations = o->probe_iterations < budget ? o->probe_iterations : budget;
    elsa_embed_dihedral_solver_set_options(emb->dihedral, &d);
    int rc = elsa_embed_dihedral_solve(ctx, emb->dihedral, T->L, emb->theta, beta, rep);
    int used = rep->iterations;
    elsa_embed_dihedral_report next;
    if (!rc && rep->stop == ELSA_STOP_ITERATIONS && used < budget &&
        !(rep->energy <= PROBE_CLOSING_ENERGY)) {
        /* one more step tells whether it converges fast */
        d.max_iterations = 1;
        elsa_embed_dihedral_solver_set_options(emb->dihedral, &d);
        memcpy(emb->beta2, beta, sizeof(double) * (size_t)emb->t->E);
        rc = elsa_embed_dihedral_solve(ctx, emb->dihedral, T->L, emb->theta, emb->beta2, &next);
        if (!rc && next.energy < 0.1 * rep->energy) {
            memcpy(beta, emb->beta2, sizeof(double) * (size_t)emb->t->E);
            next.energy_initial = rep->energy_initial;
            next.iterations += used;
            next.factorizations += rep->factorizations;
            next.evaluations += rep->evaluations;
            *rep = next;
            used = rep->iterations;
        }
    }
    if (!rc && rep->stop == ELSA_STOP_ITERATIONS && used < budget &&
        (rep->energy <= PROBE_CLOSING_ENERGY || used > o->probe_iterations)) {
        d.max_iterations = budget - used;
        elsa_embed_dihedral_solver_set_options(emb->dihedral, &d);
        rc = elsa_embed_dihedral_solve(ctx, emb->dihedral, T->L, emb->theta, beta, &next);
        next.energy_initial = rep->energy_initial;
        next.iterations += used;
        next.factorizations += rep->factorizations;
        next.evaluations += rep->evaluations;
        *rep = next;
    }
    elsa_embed_dihedral_solver_set_options(emb->dihedral, &emb->opts.dihedral);
    return rc;
}

/* Reconstructs positions from angles beta into X, aligned to the reference. */
static int reconstruct_aligned(elsa_context *ctx, elsa_embed_plan *emb, const elsa_embed_target *T,
                               const double *beta, double *X, elsa_embed_reconstruct_report *rep)
{
    int rc = elsa_embed_reconstruct(ctx, emb->recon, T->L, beta, X, rep);
    if (!rc && T->Xref && emb->opts.align)
        rc = elsa_rigid_align(ctx, emb->t->V, X, T->Xref, NULL);
    return rc;
}

/* One level of the compromise: the shell polish at weight w (0: lengths
 * alone) of c->X, then c measured. */
static int shell_level(elsa_context *ctx, elsa_embed_plan *emb, const elsa_embed_target *T,
                       const elsa_embed_target_options *o, const double *bend, double w,
                       candidate *c, elsa_embed_result *r)
{
    elsa_embed_polish_options po = emb->opts.polish;
    po.max_rel_target = 0;
    po.max_iterations = o->shell_iterations;
    po.bending = w;
    elsa_embed_polish_report pr;
    int rc = w > 0 ? elsa_embed_polish_shell(ctx, emb->polisher, T->L, bend, c->X, &po, &pr)
                   : elsa_embed_polish(ctx, emb->polisher, T->L, c->X, &po, &pr);
    if (rc)
        return rc;
    r->shell_iterations += pr.iterations;
    rc = measure(ctx, emb, T, o, c);
    return rc;
}

static void keep_candidate(const candidate *c, candidate *keep, size_t n3)
{
    double *X = keep->X;
    *keep = *c;
    keep->X = X;
    memcpy(keep->X, c->X, sizeof(double) * n3);
}

/* The shell's start into emb->X: the best, by the shell energy at the
 * first weight, of the reconstruction of the bending targets, the solve's
 * reconstruction (solved->X) and the positions of the starts marked shell
 * (aligned to the reference); scratch (V x 3) is work. */
static int shell_start(elsa_context *ctx, elsa_embed_plan *emb, const elsa_embed_target *T,
                       const elsa_embed_target_options *o, const double *bend,
                       const candidate *solved, double *scratch)
{
    const size_t n3 = 3 * (size_t)emb->t->V;
    int rc = reconstruct_aligned(ctx, emb, T, bend, emb->X, NULL);
    if (rc)
        return rc;
    elsa_embed_polish_options po = emb->opts.polish;
    po.bending = o->shell_weight;
    double best = elsa_embed_polish_objective(emb->polisher, T->L, bend, emb->X, &po);
    double f = elsa_embed_polish_objective(emb->polisher, T->L, bend, solved->X, &po);
    if (f < best) {
        best = f;
        memcpy(emb->X, solved->X, sizeof(double) * n3);
    }
    for (int32_t k = 0; k < T->n_starts; k++) {
        if (!T->starts[k].X || !T->starts[k].shell)
            continue;
        memcpy(scratch, T->starts[k].X, sizeof(double) * n3);
        if (T->Xref && emb->opts.align)
            elsa_rigid_align(NULL, emb->t->V, scratch, T->Xref, NULL);
        f = elsa_embed_polish_objective(emb->polisher, T->L, bend, scratch, &po);
        if (f < best) {
            best = f;
            memcpy(emb->X, scratch, sizeof(double) * n3);
        }
    }
    return ELSA_OK;
}

/* The elastic-shell compromise from the start in emb->X into out: the first
 * weight raised tenfold (up to shell_weight_max) until its result is
 * plausible, then lowered tenfold per level to shell_weight_min and 0; the
 * last plausible level is kept (the first level when none is), its weight
 * in *weight.  keep (V x 3 in keep->X) is work. */
static int compromise_from(elsa_context *ctx, elsa_embed_plan *emb, const elsa_embed_target *T,
                           const elsa_embed_target_options *o, const double *bend, candidate *out,
                           candidate *keep, double *weight, elsa_embed_result *r)
{
    const size_t n3 = 3 * (size_t)emb->t->V;
    int rc = ELSA_OK;
    double w = o->shell_weight;
    for (;; w *= 10) {
        memcpy(out->X, emb->X, sizeof(double) * n3);
        rc = shell_level(ctx, emb, T, o, bend, w, out, r);
        if (rc || out->plausible || !(w * 10 <= o->shell_weight_max * 1.0000001))
            break;
    }
    if (rc)
        return rc;
    keep_candidate(out, keep, n3);
    *weight = w;
    while (keep->plausible && w > 0) {
        w = w > o->shell_weight_min * 1.0000001 ? w / 10 : 0;
        if ((rc = shell_level(ctx, emb, T, o, bend, w, out, r)))
            return rc;
        if (!out->plausible)
            break;
        keep_candidate(out, keep, n3);
        *weight = w;
    }
    keep_candidate(keep, out, n3);
    return ELSA_OK;
}

/* Further shell starts tried when the first one's compromise is not
 * plausible: the starts' own positions, nearest first. */
#define SHELL_FALLBACKS 2

/* The compromise into out->X: from the best shell start (shell_start), and
 * when that is not plausible from up to SHELL_FALLBACKS starts' own
 * positions (real meshes: a surface that bends as the examples do), the
 * best by the score kept. */
static int compromise(elsa_context *ctx, elsa_embed_plan *emb, const elsa_embed_target *T,
                      const elsa_embed_target_options *o, const double *bend,
                      const candidate *solved, candidate *out, elsa_embed_result *r)
{
    const size_t n3 = 3 * (size_t)emb->t->V;
    const double t0 = elsa_now();
    candidate keep = {.X = emb->X3}, best = {.X = emb->X4};
    double w = 0;
    int rc = shell_start(ctx, emb, T, o, bend, solved, out->X);
    if (!rc)
        rc = compromise_from(ctx, emb, T, o, bend, out, &keep, &w, r);
    if (!rc)
        keep_candidate(out, &best, n3);
    r->bending_weight = w;
    for (int32_t k = 0, tries = 0; !rc && !best.plausible && k < T->n_starts &&
                                   tries < SHELL_FALLBACKS; k++) {
        if (!T->starts[k].X || T->starts[k].shell)
            continue;
        tries++;
        memcpy(emb->X, T->starts[k].X, sizeof(double) * n3);
        if (T->Xref && emb->opts.align)
            elsa_rigid_align(NULL, emb->t->V, emb->X, T->Xref, NULL);
        rc = compromise_from(ctx, emb, T, o, bend, out, &keep, &w, r);
        if (!rc && better(out, &best, T)) {
            keep_candidate(out, &best, n3);
            r->bending_weight = w;
        }
    }
    if (rc)
        return rc;
    keep_candidate(&best, out, n3);
    r->seconds_compromise = elsa_now() - t0;
    return ELSA_OK;
}

static int check_target(elsa_context *ctx, const elsa_embed_plan *emb, const elsa_embed_target *T)
{
    if (!T || !T->L)
        return elsa_error(ctx, ELSA_EUSAGE, "embed target: no target lengths");
    if (T->n_starts < 0 || (T->n_starts > 0 && !T->starts))
        return elsa_error(ctx, ELSA_EUSAGE, "embed target: %d starts without a list",
                          T->n_starts);
    for (int32_t k = 0; k < T->n_starts; k++)
        if (!T->starts[k].beta && !T->starts[k].X)
            return elsa_error(ctx, ELSA_EUSAGE, "embed target: start %d has neither angles "
                              "nor positions", k);
    if (T->range && T->range->E != emb->t->E)
        return elsa_error(ctx, ELSA_EUSAGE, "embed target: the bending range has %d edges, "
                          "the mesh %d", T->range->E, emb->t->E);
    int rc = emb->opts.check_lengths ? elsa_mesh_lengths_check(ctx, emb->t, T->L, NULL) : 0;
    for (int32_t e = 0; !rc && e < emb->t->E; e++)
        if (!(T->L[e] > 0) || !isfinite(T->L[e]))
            rc = elsa_error(ctx, ELSA_EINPUT, "edge %d: length %g is not positive and finite", e,
                            T->L[e]);
    return rc;
}

/* The final report of the kept candidate c. */
static void finish(elsa_embed_plan *emb, const elsa_embed_target *T,
                   const elsa_embed_target_options *o, const candidate *c, double *X,
                   elsa_embed_result *r)
{
    const elsa_topology *t = emb->t;
    if (c->X != X)
        memcpy(X, c->X, sizeof(double) * 3 * (size_t)t->V);
    if (T->Xref && emb->opts.align)
        elsa_rigid_align(NULL, t->V, X, T->Xref, &r->align_rms);
    elsa_embed_length_errors(t, X, T->L, &r->rms_rel, &r->max_rel, &r->rms_rel_edge,
                             &r->max_rel_edge);
    elsa_mesh_bending_angles(t, X, emb->beta);
    r->closure_energy_final = elsa_embed_closure_energy(t, emb->theta, emb->beta, NULL);
    r->flipped = elsa_embed_folded_faces(t, emb->guess, emb->beta);
    r->outside = T->range ? c->outside : -1;
    r->outside_edges = c->outside_edges;
    r->outside_max = o->outside_max;
    r->self_intersections = c->intersections;
    r->example_intersections = T->example_intersections;
    r->plausible = c->plausible;
}

int elsa_embed_plan_embed_target(elsa_context *ctx, elsa_embed_plan *emb,
                                 const elsa_embed_target *T, const elsa_embed_target_options *opts,
                                 double *X, elsa_embed_result *res)
{
    const elsa_embed_target_options o = opts ? *opts : elsa_embed_target_options_default();
    const elsa_topology *t = emb->t;
    int rc = check_target(ctx, emb, T);
    if (!rc)
        rc = work_buffers(ctx, emb);
    if (rc)
        return rc;
    elsa_embed_result r;
    memset(&r, 0, sizeof r);
    r.align_rms = -1;
    r.seconds_analysis = emb->seconds_analysis;
    const double t0 = elsa_now();
    elsa_mesh_corner_angles(t, T->L, emb->theta);
    r.start = choose_start(emb, T, emb->beta, &r.start_energy);
    memcpy(emb->guess, emb->beta, sizeof(double) * (size_t)t->E);
    rc = probe_solve(ctx, emb, T, &o, emb->beta, &r.dihedral);
    r.closure_energy = r.closure_energy_unrepaired = r.dihedral.energy;
    r.seconds_dihedral = elsa_now() - t0;
    candidate solved = {.X = X};
    if (!rc)
        rc = reconstruct_aligned(ctx, emb, T, emb->beta, X, &r.reconstruct);
    r.seconds_frames = r.reconstruct.seconds_frames;
    r.seconds_positions = r.reconstruct.seconds_positions;
    if (!rc)
        rc = measure(ctx, emb, T, &o, &solved);
    if (rc)
        return rc;
    r.rms_rel_unpolished = solved.rms_edge;
    r.max_rel_unpolished = solved.max_rel;
    const candidate *kept = &solved;
    candidate shell = {.X = emb->X2};
    int compromised = 0;
    /* a solve that closes and stays plausible is the realisable branch; with
     * the polish off there is no stage in positions */
    if (!(solved.max_rel <= emb->opts.polish_threshold && solved.plausible) &&
        emb->opts.polish_mode != ELSA_POLISH_OFF) {
        compromised = 1;
        /* bending targets: the statistic's own, else the start's */
        const double *bend = T->beta ? T->beta : emb->guess;
        rc = compromise(ctx, emb, T, &o, bend, &solved, &shell, &r);
        if (rc)
            return rc;
        if (better(&shell, &solved, T)) {
            kept = &shell;
            r.compromise = 1;
            r.polished = 1;
        }
    }
    /* converged: the compromise ran (a minimiser of its own energy; when the
     * cut solve is kept instead, the compromise was worse and plausibility
     * says why); the solve converged; or the probe (not the iteration
     * budget) cut it where it closes to the polish threshold */
    const int probe_cut = r.dihedral.stop == ELSA_STOP_ITERATIONS &&
                          r.dihedral.iterations < emb->opts.dihedral.max_iterations;
    r.converged = compromised || r.dihedral.converged ||
                  (probe_cut && solved.max_rel <= emb->opts.polish_threshold);
    r.seconds_polish = r.seconds_compromise;
    finish(emb, T, &o, kept, X, &r);
    for (int32_t i = 0; i < 3 * t->V; i++)
        if (!isfinite(X[i]))
            return elsa_error(ctx, ELSA_ENUMERIC, "embedding produced a non-finite position "
                              "(vertex %d)", i / 3);
    r.seconds_total = elsa_now() - t0;
    if (res)
        *res = r;
    return ELSA_OK;
}

int elsa_embed_face_values(elsa_context *ctx, const elsa_topology *t, const double *X,
                           const double *L, const elsa_embed_bending_range *range, double margin,
                           double *values)
{
    uint8_t *flags = elsa_malloc(ctx, (size_t)(t->E > t->F ? t->E : t->F), 1);
    double *beta = range ? elsa_malloc(ctx, (size_t)t->E, sizeof(double)) : NULL;
    if (!flags || (range && !beta)) {
        elsa_free(flags);
        elsa_free(beta);
        return ELSA_ENOMEM;
    }
    if (range) {
        elsa_mesh_bending_angles(t, X, beta);
        elsa_embed_bending_range_outside(range, beta, margin, NULL, flags);
    }
    for (int32_t f = 0; f < t->F; f++) {
        double worst = 0;
        int out = 0;
        for (int k = 0; k < 3; k++) {
            int32_t e = t->face_edges[3 * f + k];
            const double *a = X + 3 * t->edges[2 * e], *b = X + 3 * t->edges[2 * e + 1];
            double d0 = b[0] - a[0], d1 = b[1] - a[1], d2 = b[2] - a[2];
            worst = fmax(worst, fabs(sqrt(d0 * d0 + d1 * d1 + d2 * d2) - L[e]) / L[e]);
            out |= range && flags[e];
        }
        values[3 * f] = worst;
        values[3 * f + 1] = out;
    }
    elsa_free(beta);
    int rc = elsa_mesh_self_intersections(ctx, t, X, flags, NULL);
    for (int32_t f = 0; !rc && f < t->F; f++)
        values[3 * f + 2] = (flags[f] & ELSA_INTERSECT_PAIR) != 0;
    elsa_free(flags);
    return rc;
}

void elsa_embed_examples_free(elsa_embed_examples **x)
{
    if (!x || !*x)
        return;
    elsa_free((*x)->beta);
    elsa_free((*x)->X);
    elsa_free((*x)->starts);
    elsa_embed_bending_range_free(&(*x)->range);
    elsa_free(*x);
    *x = NULL;
}

int elsa_embed_examples_alloc(elsa_context *ctx, const elsa_topology *t, int32_t n,
                              const double *const *X, int intersections,
                              elsa_embed_examples **out)
{
    if (n < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "examples: %d meshes (at least 1)", n);
    elsa_embed_examples *x = elsa_malloc(ctx, 1, sizeof *x);
    if (!x)
        return ELSA_ENOMEM;
    x->n = n;
    x->E = t->E;
    x->V = t->V;
    const size_t n3 = 3 * (size_t)t->V;
    x->beta = elsa_malloc(ctx, (size_t)n * (size_t)t->E, sizeof(double));
    x->X = elsa_malloc(ctx, (size_t)n * n3, sizeof(double));
    x->starts = elsa_malloc(ctx, (size_t)n, sizeof *x->starts);
    int rc = x->beta && x->X && x->starts ? elsa_embed_bending_range_alloc(ctx, t->E, &x->range)
                                          : ELSA_ENOMEM;
    elsa_intersector *it = NULL;
    if (!rc && intersections)
        rc = elsa_intersector_alloc(ctx, t, &it);
    x->intersections = it ? 0 : -1;
    for (int32_t k = 0; !rc && k < n; k++) {
        double *b = x->beta + (size_t)k * (size_t)t->E;
        elsa_mesh_bending_angles(t, X[k], b);
        elsa_embed_bending_range_add(x->range, b);
        memcpy(x->X + (size_t)k * n3, X[k], sizeof(double) * n3);
        x->starts[k].beta = b;
        x->starts[k].X = x->X + (size_t)k * n3;
        x->starts[k].name = "example";
        elsa_intersect_report ir;
        if (it && !(rc = elsa_intersector_self_intersections(ctx, it, X[k], NULL, &ir)) &&
            ir.pairs > x->intersections)
            x->intersections = ir.pairs;
    }
    elsa_intersector_free(&it);
    if (rc) {
        elsa_embed_examples_free(&x);
        return rc;
    }
    *out = x;
    return ELSA_OK;
}

void elsa_embed_examples_target(const elsa_embed_examples *x, const double *L, const double *beta,
                                const double *Xref, elsa_embed_target *T)
{
    memset(T, 0, sizeof *T);
    T->L = L;
    T->beta = beta;
    T->Xref = Xref;
    T->n_starts = x->n;
    T->starts = x->starts;
    T->range = x->range;
    T->example_intersections = x->intersections;
}
