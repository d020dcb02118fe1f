/* elsa embed: the reusable embedder and the one-shot call. */
#include "embed/embedder.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "embed/closure.h"
#include "embed/embedder_internal.h"
#include "mesh/geometry.h"
#include "mesh/rigid.h"

elsa_embed_options elsa_embed_options_default(void)
{
    elsa_embed_options o;
    memset(&o, 0, sizeof o);
    o.dihedral = elsa_embed_dihedral_options_default();
    o.polish = elsa_embed_polish_options_default();
    /* a tenth of polish_threshold: further, the polish of a compromise crawls
     * (each further halving of max_rel costs more steps than the last) */
    o.polish.max_rel_target = 1e-4;
    o.polish_mode = ELSA_POLISH_AUTO;
    o.polish_threshold = 1e-3;
    o.retry_threshold = 0.01;
    o.repair = elsa_embed_repair_options_default();
    o.align = 1;
    o.check_lengths = 1;
    return o;
}

void elsa_embed_plan_free(elsa_embed_plan **emb)
{
    if (!emb || !*emb)
        return;
    elsa_embed_plan *e = *emb;
    elsa_embed_dihedral_solver_free(&e->dihedral);
    elsa_embed_reconstructor_free(&e->recon);
    elsa_embed_polisher_free(&e->polisher);
    elsa_free(e->theta);
    elsa_free(e->beta);
    elsa_free(e->guess);
    elsa_free(e->trial);
    elsa_free(e->X);
    elsa_free(e->X2);
    elsa_free(e->X3);
    elsa_free(e->X4);
    elsa_free(e->beta2);
    elsa_intersector_free(&e->intersector);
    elsa_free(e);
    *emb = NULL;
}

void elsa_embed_plan_set_options(elsa_embed_plan *emb, const elsa_embed_options *opts)
{
    emb->opts = opts ? *opts : elsa_embed_options_default();
    elsa_embed_dihedral_solver_set_options(emb->dihedral, &emb->opts.dihedral);
}

int elsa_embed_plan_alloc(elsa_context *ctx, const elsa_topology *t, const elsa_embed_options *opts,
                          elsa_embed_plan **out)
{
    double t0 = elsa_now();
    elsa_embed_plan *e = elsa_malloc(ctx, 1, sizeof *e);
    if (!e)
        return ELSA_ENOMEM;
    e->t = t;
    e->opts = opts ? *opts : elsa_embed_options_default();
    int rc = elsa_embed_dihedral_solver_alloc(ctx, t, &e->opts.dihedral, &e->dihedral);
    if (!rc)
        rc = elsa_embed_reconstructor_alloc(ctx, t, &e->recon);
    if (!rc) {
        e->theta = elsa_malloc(ctx, (size_t)t->F * 3, sizeof(double));
        e->beta = elsa_malloc(ctx, (size_t)t->E, sizeof(double));
        e->guess = elsa_malloc(ctx, (size_t)t->E, sizeof(double));
        e->X = elsa_malloc(ctx, (size_t)t->V * 3, sizeof(double));
        if (!e->theta || !e->beta || !e->guess || !e->X)
            rc = ELSA_ENOMEM;
    }
    if (rc) {
        elsa_embed_plan_free(&e);
        return rc;
    }
    e->seconds_analysis = elsa_now() - t0;
    *out = e;
    return ELSA_OK;
}

void elsa_embed_length_errors(const elsa_topology *t, const double *X, const double *L,
                              double *rms_rel, double *max_rel, double *rms_rel_edge,
                              int32_t *max_rel_edge)
{
    double s2 = 0, sL = 0, rel2 = 0, mx = 0;
    int32_t arg = -1;
    for (int32_t e = 0; e < t->E; e++) {
        const double *a = X + 3 * t->edges[2 * e], *b = X + 3 * t->edges[2 * e + 1];
        double d0 = b[0] - a[0], d1 = b[1] - a[1], d2 = b[2] - a[2];
        double l = sqrt(d0 * d0 + d1 * d1 + d2 * d2), err = l - L[e], rel = fabs(err) / L[e];
        s2 += err * err;
        sL += L[e];
        rel2 += rel * rel;
        if (rel > mx || arg < 0) {
            mx = rel;
            arg = e;
        }
    }
    if (rms_rel)
        *rms_rel = sqrt(s2) / sL;
    if (max_rel)
        *max_rel = mx;
    if (rms_rel_edge)
        *rms_rel_edge = sqrt(rel2 / t->E);
    if (max_rel_edge)
        *max_rel_edge = arg;
}

int elsa_embed_result_usable(const elsa_embed_result *r, char *why, size_t size)
{
    char buf[256];
    int ok = 0;
    if (!r->converged)
        snprintf(buf, sizeof buf, "did not converge (stop: %s, closure energy %.3g)",
                 elsa_embed_stop_reason_name(r->dihedral.stop), r->closure_energy);
    else if (!(r->max_rel <= ELSA_EMBED_MAX_REL_USABLE))
        snprintf(buf, sizeof buf, "misses edge %d by %.3g%% (max_rel %.3g > %g): no realisation "
                 "of its targets", r->max_rel_edge, 100 * r->max_rel, r->max_rel,
                 ELSA_EMBED_MAX_REL_USABLE);
    else if (r->outside > r->outside_max && r->outside >= 0)
        snprintf(buf, sizeof buf, "bends %.3g%% of its interior edges outside the examples' "
                 "range (outside %.4g > %g): crumpled", 100 * r->outside, r->outside,
                 r->outside_max);
    else if (r->example_intersections >= 0 && r->self_intersections > r->example_intersections)
        snprintf(buf, sizeof buf, "intersects itself (%lld face pairs, the examples at most "
                 "%lld)", (long long)r->self_intersections, (long long)r->example_intersections);
    else {
        snprintf(buf, sizeof buf, "usable");
        ok = 1;
    }
    if (why && size)
        snprintf(why, size, "%s", buf);
    return ok;
}

int32_t elsa_embed_flipped_faces(const elsa_topology *t, const double *X, const double *Xref)
{
    int32_t flipped = 0;
    for (int32_t f = 0; f < t->F; f++) {
        const int32_t *v = t->faces + 3 * f;
        double n[2][3];
        for (int m = 0; m < 2; m++) {
            const double *P = m ? Xref : X;
            double u[3], w[3];
            for (int k = 0; k < 3; k++) {
                u[k] = P[3 * v[1] + k] - P[3 * v[0] + k];
                w[k] = P[3 * v[2] + k] - P[3 * v[0] + k];
            }
            n[m][0] = u[1] * w[2] - u[2] * w[1];
            n[m][1] = u[2] * w[0] - u[0] * w[2];
            n[m][2] = u[0] * w[1] - u[1] * w[0];
        }
        flipped += n[0][0] * n[1][0] + n[0][1] * n[1][1] + n[0][2] * n[1][2] < 0;
    }
    return flipped;
}

int32_t elsa_embed_folded_faces(const elsa_topology *t, const double *guess, const double *beta)
{
    int32_t n = 0;
    for (int32_t f = 0; f < t->F; f++)
        for (int k = 0; k < 3; k++) {
            int32_t e = t->face_edges[3 * f + k];
            if (isfinite(guess[e]) && isfinite(beta[e]) &&
                fabs(remainder(beta[e] - guess[e], 2 * M_PI)) > M_PI / 2) {
                n++;
                break;
            }
        }
    return n;
}

/* Polishes the reference too and keeps it in X when it fits L better (per-
 * edge rms): the second start of retry_threshold. */
static int polish_reference(elsa_context *ctx, elsa_embed_plan *emb, const double *L,
                            const double *Xref, double *X, elsa_embed_result *r)
{
    const elsa_topology *t = emb->t;
    elsa_embed_polish_report pr;
    memcpy(emb->X, Xref, sizeof(double) * 3 * (size_t)t->V);
    int rc = elsa_embed_polish(ctx, emb->polisher, L, emb->X, &emb->opts.polish, &pr);
    if (rc)
        return rc;
    r->polish_retried = 1;
    double rms, mx, edge;
    int32_t arg;
    elsa_embed_length_errors(t, emb->X, L, &rms, &mx, &edge, &arg);
    if (!(edge < r->rms_rel_edge))
        return ELSA_OK;
    memcpy(X, emb->X, sizeof(double) * 3 * (size_t)t->V);
    if (emb->opts.align)
        elsa_rigid_align(ctx, t->V, X, Xref, &r->align_rms);
    elsa_embed_length_errors(t, X, L, &r->rms_rel, &r->max_rel, &r->rms_rel_edge,
                             &r->max_rel_edge);
    r->polish_from_reference = 1;
    r->polish = pr;
    return ELSA_OK;
}

/* Up to repair_rounds local repairs of a stalled solve in emb->beta (closure
 * energy r->closure_energy): each from the reconstruction of the current
 * angles, solved again, kept when the energy falls tenfold; one not kept is
 * followed by one round on a wider patch, and the repairs end at the second
 * in a row not kept. */
static int repair_rounds(elsa_context *ctx, elsa_embed_plan *emb, const double *L, double t_solve,
                         elsa_embed_result *r)
{
    const elsa_topology *t = emb->t;
    const double t0 = elsa_now();
    r->closure_energy_unrepaired = r->closure_energy;
    if (!emb->trial && !(emb->trial = elsa_malloc(ctx, (size_t)t->E, sizeof(double))))
        return ELSA_ENOMEM;
    int rc = ELSA_OK, widened = 0;
    for (int k = 0; k < emb->opts.repair_rounds && !rc; k++) {
        if (r->closure_energy <= emb->opts.dihedral.energy_tol)
            break;
        /* a repair not kept is tried once more on a wider patch (2 rings + 1
         * around the vertices above a hundredth of the fraction): the 16k
         * re-embed of bench_embed stopped at 9e-17 on the default patch and
         * went on to 1e-25 on a wider one */
        elsa_embed_repair_options ro = emb->opts.repair;
        if (widened) {
            ro.rings = 2 * ro.rings + 1;
            ro.hot_fraction *= 0.01;
        }
        int32_t patch = 0;
        rc = elsa_embed_reconstruct(ctx, emb->recon, L, emb->beta, emb->X, NULL);
        if (!rc)
            rc = elsa_embed_repair_guess(ctx, t, emb->theta, emb->beta, emb->X, &ro, emb->trial,
                                         &patch);
        elsa_embed_dihedral_report d = {0};
        const double t_round = elsa_now() - t_solve;
        if (!rc && patch > 0)
            rc = elsa_embed_dihedral_solve(ctx, emb->dihedral, L, emb->theta, emb->trial, &d);
        r->repair_iterations += d.iterations;
        r->repair_factorizations += d.factorizations;
        if (rc == ELSA_ENUMERIC) { /* a repair that breaks down is one not kept */
            elsa_context_clear(ctx);
            rc = ELSA_OK;
            break;
        }
        if (rc || patch == 0)
            break;
        if (!(d.energy < 0.1 * r->closure_energy)) {
            if (widened)
                break;
            widened = 1;
            continue;
        }
        widened = 0;
        memcpy(emb->beta, emb->trial, sizeof(double) * (size_t)t->E);
        /* thresholds first reached by a kept repair, timed from the first solve */
        elsa_embed_dihedral_report *f = &r->dihedral;
        for (int j = 0; j < ELSA_DECADES; j++)
            if (f->time_to[j] < 0 && d.time_to[j] >= 0)
                f->time_to[j] = t_round + d.time_to[j];
        if (f->time_to_1e6 < 0 && d.time_to_1e6 >= 0)
            f->time_to_1e6 = t_round + d.time_to_1e6;
        if (f->time_to_1e12 < 0 && d.time_to_1e12 >= 0)
            f->time_to_1e12 = t_round + d.time_to_1e12;
        r->closure_energy = d.energy;
        r->converged = d.converged;
        r->repairs++;
    }
    r->seconds_repair = elsa_now() - t0;
    return rc;
}

int elsa_embed_plan_embed(elsa_context *ctx, elsa_embed_plan *emb, const double *L, double *beta,
                          const double *Xref, double *X, elsa_embed_result *res)
{
    const elsa_topology *t = emb->t;
    elsa_embed_result r;
    memset(&r, 0, sizeof r);
    r.flipped = -1;
    r.align_rms = -1;
    r.outside = -1;
    r.self_intersections = r.example_intersections = -1;
    r.plausible = 1;
    r.start = -1;
    r.seconds_analysis = emb->seconds_analysis;
    double t0 = elsa_now();
    int rc = emb->opts.check_lengths ? elsa_mesh_lengths_check(ctx, t, L, NULL) : ELSA_OK;
    for (int32_t e = 0; !rc && e < t->E; e++) /* never embed lengths out of range */
        if (!elsa_length_ok(L[e]))
            rc = elsa_error(ctx, ELSA_EINPUT, "edge %d: length %g is outside the lengths elsa "
                            "takes [%g, %g]", e, L[e], ELSA_LENGTH_MIN, ELSA_LENGTH_MAX);
    if (rc)
        return rc;
    /* initial guess */
    if (beta)
        memcpy(emb->beta, beta, sizeof(double) * (size_t)t->E);
    else if (Xref)
        elsa_mesh_bending_angles(t, Xref, emb->beta);
    else
        memset(emb->beta, 0, sizeof(double) * (size_t)t->E);
    memcpy(emb->guess, emb->beta, sizeof(double) * (size_t)t->E);
    elsa_mesh_corner_angles(t, L, emb->theta);
    const double t_solve = elsa_now();
    rc = elsa_embed_dihedral_solve(ctx, emb->dihedral, L, emb->theta, emb->beta, &r.dihedral);
    r.closure_energy = r.closure_energy_unrepaired = r.dihedral.energy;
    r.converged = r.dihedral.converged;
    if (!rc && emb->opts.repair_rounds > 0)
        rc = repair_rounds(ctx, emb, L, t_solve, &r);
    double t1 = elsa_now();
    r.seconds_dihedral = t1 - t0;
    if (!rc)
        rc = elsa_embed_reconstruct(ctx, emb->recon, L, emb->beta, X, &r.reconstruct);
    r.seconds_frames = r.reconstruct.seconds_frames;
    r.seconds_positions = r.reconstruct.seconds_positions;
    if (!rc && Xref && emb->opts.align)
        rc = elsa_rigid_align(ctx, t->V, X, Xref, &r.align_rms);
    if (rc)
        return rc;
    double rec_edge;
    elsa_embed_length_errors(t, X, L, &r.rms_rel_unpolished, &r.max_rel_unpolished, &rec_edge,
                             NULL);
    /* Targets far from realisable: where the least-squares compromise
     * reconstructs worse than the reference itself fits, polish from the
     * reference instead. */
    if (Xref && emb->opts.polish_mode != ELSA_POLISH_OFF) {
        double ref_rms, ref_max, ref_edge;
        elsa_embed_length_errors(t, Xref, L, &ref_rms, &ref_max, &ref_edge, NULL);
        /* only when the reconstruction is poor: an exact one is never
         * replaced by the reference (that would hide what was solved) */
        if (rec_edge > emb->opts.polish_threshold && ref_edge < 0.5 * rec_edge) {
            memcpy(X, Xref, sizeof(double) * 3 * (size_t)t->V);
            r.polish_from_reference = 1;
            r.rms_rel_unpolished = ref_rms;
            r.max_rel_unpolished = ref_max;
        }
    }
    int polish = emb->opts.polish_mode == ELSA_POLISH_ON || r.polish_from_reference ||
                 (emb->opts.polish_mode == ELSA_POLISH_AUTO &&
                  r.max_rel_unpolished > emb->opts.polish_threshold);
    double t2 = elsa_now();
    if (polish) {
        /* analysed at the first polish: exact targets never pay for it */
        if (!emb->polisher)
            rc = elsa_embed_polisher_alloc(ctx, t, &emb->polisher);
        if (!rc)
            rc = elsa_embed_polish(ctx, emb->polisher, L, X, &emb->opts.polish, &r.polish);
        if (rc)
            return rc;
        r.polished = 1;
        if (Xref && emb->opts.align)
            elsa_rigid_align(ctx, t->V, X, Xref, &r.align_rms);
    }
    elsa_embed_length_errors(t, X, L, &r.rms_rel, &r.max_rel, &r.rms_rel_edge, &r.max_rel_edge);
    if (polish && Xref && !r.polish_from_reference && emb->opts.retry_threshold > 0 &&
        r.max_rel > emb->opts.retry_threshold) {
        rc = polish_reference(ctx, emb, L, Xref, X, &r);
        if (rc)
            return rc;
    }
    r.seconds_polish = polish ? elsa_now() - t2 : 0;
    for (int32_t i = 0; i < 3 * t->V; i++)
        if (!isfinite(X[i]))
            return elsa_error(ctx, ELSA_ENUMERIC, "embedding produced a non-finite position "
                              "(vertex %d)", i / 3);
    /* The output's own angles: after a polish they differ from the solve's. */
    elsa_mesh_bending_angles(t, X, emb->beta);
    r.closure_energy_final = elsa_embed_closure_energy(t, emb->theta, emb->beta, NULL);
    r.flipped = elsa_embed_folded_faces(t, emb->guess, emb->beta);
    if (beta)
        memcpy(beta, emb->beta, sizeof(double) * (size_t)t->E);
    r.seconds_total = elsa_now() - t0;
    if (res)
        *res = r;
    return ELSA_OK;
}

int elsa_embed(elsa_context *ctx, const elsa_topology *t, const double *L, double *beta,
               const double *Xref, const elsa_embed_options *opts, double *X,
               elsa_embed_result *res)
{
    elsa_embed_plan *emb = NULL;
    int rc = elsa_embed_plan_alloc(ctx, t, opts, &emb);
    if (!rc)
        rc = elsa_embed_plan_embed(ctx, emb, L, beta, Xref, X, res);
    if (!rc && res)
        res->seconds_analysis = emb->seconds_analysis;
    elsa_embed_plan_free(&emb);
    return rc;
}
