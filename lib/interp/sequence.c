/* elsa interp: sequences of in-between meshes (see sequence.h). */
#include "interp/sequence.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "embed/closure.h"
#include "embed/target.h"
#include "interp/combine.h"
#include "mesh/geometry.h"
#include "mesh/rigid.h"

struct elsa_interp {
    const elsa_topology *t;
    elsa_interp_options o;
    int32_t K;
    double *L_in, *beta_in, *X_in;  /* K x E, K x E, K x 3V (aligned to input 0) */
    const double **Lp, **bp;        /* K pointers into L_in, beta_in */
    elsa_embed_plan *emb;
    elsa_embed_reconstructor *recon; /* key-frame mode only */
    elsa_embed_polisher *polisher;   /* key-frame mode: fill frames (made at first use) */
    double seconds_analysis;
    int closed;
    /* the sequence */
    elsa_interp_path *path;
    int32_t next;                   /* next frame to produce */
    int has_prev;                   /* X_prev holds frame next-1 */
    double *X_prev;                 /* 3V: the previous frame's output */
    int has_key;                    /* an embedded frame exists (beta_a, bc_a) */
    int32_t key_a;                  /* the last embedded frame already output */
    double *beta_a, *bc_a;          /* its output angles, its combined angles */
    int32_t key_b;                  /* an embedded frame not yet output (-1: none) */
    double *X_b, *beta_b, *bc_b;
    elsa_interp_frame rep_b;
    /* plausibility (o.plausible): the inputs as examples (embed/target.h) */
    elsa_embed_examples *examples;
    elsa_embed_start *starts;       /* K + 1: the warm guess, then the inputs */
    double warm_weight;             /* the last frame's compromise weight (-1: none) */
    elsa_interp_totals totals;
    elsa_interp_totals totals_before; /* before the last frame made */
    int can_withhold;               /* the last call to next made a frame */
    /* work */
    double *L, *bc, *beta, *theta, *scratch, *X_alt;
};

static void totals_start(elsa_interp_totals *T);

elsa_interp_options elsa_interp_options_default(void)
{
    elsa_interp_options o;
    memset(&o, 0, sizeof o);
    o.mode = ELSA_INTERP_EMBED;
    o.squared = 0;
    o.keyframe_every = 1;
    o.warm = ELSA_WARM_PREDICT;
    o.clamp = 0;
    o.clamp_margin = 1e-3;
    o.align = 1;
    o.retry_cold = 1;
    o.polish_fill = 1;
    o.plausible = 1;
    o.target = elsa_embed_target_options_default();
    o.embed = elsa_embed_options_default();
    /* warm starts are close: little initial damping takes fewer damped
     * steps to the same results */
    o.embed.dihedral.initial_damping = 1e-6;
    return o;
}

void elsa_interp_free(elsa_interp **sp)
{
    if (!sp || !*sp)
        return;
    elsa_interp *s = *sp;
    elsa_embed_plan_free(&s->emb);
    elsa_embed_reconstructor_free(&s->recon);
    elsa_embed_polisher_free(&s->polisher);
    elsa_interp_path_free(&s->path);
    elsa_embed_examples_free(&s->examples);
    elsa_free(s->starts);
    double *arrays[] = {s->L_in, s->beta_in, s->X_in, s->X_prev, s->beta_a, s->bc_a, s->X_b,
                        s->beta_b, s->bc_b, s->L, s->bc, s->beta, s->theta, s->scratch,
                        s->X_alt};
    for (size_t i = 0; i < sizeof arrays / sizeof *arrays; i++)
        elsa_free(arrays[i]);
    elsa_free(s->Lp);
    elsa_free(s->bp);
    elsa_free(s);
    *sp = NULL;
}

/* The inputs as examples, and the start list: the warm guess, then them. */
static int plausibility_alloc(elsa_context *ctx, elsa_interp *s, const double *const *X)
{
    int rc = elsa_embed_examples_alloc(ctx, s->t, s->K, X, s->o.target.intersections,
                                       &s->examples);
    s->starts = rc ? NULL : elsa_malloc(ctx, (size_t)s->K + 1, sizeof *s->starts);
    if (!rc && !s->starts)
        return ELSA_ENOMEM;
    for (int32_t k = 0; !rc && k < s->K; k++)
        s->starts[k + 1] = s->examples->starts[k];
    return rc;
}

int elsa_interp_alloc(elsa_context *ctx, const elsa_topology *t, int32_t K,
                      const double *const *X, const elsa_interp_options *opts, elsa_interp **out)
{
    elsa_interp_options o = opts ? *opts : elsa_interp_options_default();
    if (K < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: no input meshes");
    if (o.mode != ELSA_INTERP_EMBED && o.mode != ELSA_INTERP_VERTEX)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: unknown mode %d", o.mode);
    if (o.keyframe_every < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: key frames every %d frames (need >= 1)",
                          o.keyframe_every);
    if (o.warm < ELSA_WARM_PREDICT || o.warm > ELSA_WARM_ANCHORED)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: unknown warm-start mode %d", o.warm);
    if (o.clamp && !(o.clamp_margin > 0 && o.clamp_margin < 0.5))
        return elsa_error(ctx, ELSA_EUSAGE, "interp: clamp margin %g not in (0, 0.5)",
                          o.clamp_margin);
    double t0 = elsa_now();
    const size_t E = (size_t)t->E, V3 = 3 * (size_t)t->V, Kz = (size_t)K;
    elsa_interp *s = elsa_malloc(ctx, 1, sizeof *s);
    if (!s)
        return ELSA_ENOMEM;
    s->t = t;
    s->o = o;
    s->o.embed.align = o.align;
    s->K = K;
    s->key_b = -1;
    s->closed = t->n_boundary_edges == 0;
    s->totals.first_clamped = -1;
    totals_start(&s->totals);
    s->L_in = elsa_malloc(ctx, Kz * E, sizeof(double));
    s->beta_in = elsa_malloc(ctx, Kz * E, sizeof(double));
    s->X_in = elsa_malloc(ctx, Kz * V3, sizeof(double));
    s->Lp = elsa_malloc(ctx, Kz, sizeof *s->Lp);
    s->bp = elsa_malloc(ctx, Kz, sizeof *s->bp);
    s->X_prev = elsa_malloc(ctx, V3, sizeof(double));
    s->X_b = elsa_malloc(ctx, V3, sizeof(double));
    s->X_alt = elsa_malloc(ctx, V3, sizeof(double));
    s->beta_a = elsa_malloc(ctx, E, sizeof(double));
    s->bc_a = elsa_malloc(ctx, E, sizeof(double));
    s->beta_b = elsa_malloc(ctx, E, sizeof(double));
    s->bc_b = elsa_malloc(ctx, E, sizeof(double));
    s->L = elsa_malloc(ctx, E, sizeof(double));
    s->bc = elsa_malloc(ctx, E, sizeof(double));
    s->beta = elsa_malloc(ctx, E, sizeof(double));
    s->scratch = elsa_malloc(ctx, E, sizeof(double));
    s->theta = elsa_malloc(ctx, 3 * (size_t)t->F, sizeof(double));
    int rc = ELSA_OK;
    if (!s->L_in || !s->beta_in || !s->X_in || !s->Lp || !s->bp || !s->X_prev || !s->X_b ||
        !s->beta_a || !s->bc_a || !s->beta_b || !s->bc_b || !s->L || !s->bc || !s->beta ||
        !s->scratch || !s->theta || !s->X_alt)
        rc = ELSA_ENOMEM;
    for (int32_t k = 0; !rc && k < K; k++) {
        double *Lk = s->L_in + k * E, *Xk = s->X_in + k * V3;
        memcpy(Xk, X[k], sizeof(double) * V3);
        elsa_mesh_edge_lengths(t, Xk, Lk);
        for (int32_t e = 0; e < t->E && !rc; e++)
            if (!(Lk[e] > 0) || !isfinite(Lk[e]))
                rc = elsa_error(ctx, ELSA_EINPUT, "input %d: edge %d (%d, %d) has length %g", k,
                                e, t->edges[2 * e], t->edges[2 * e + 1], Lk[e]);
        elsa_mesh_bending_angles(t, Xk, s->beta_in + k * E);
        s->Lp[k] = Lk;
        s->bp[k] = s->beta_in + k * E;
        if (!rc && k > 0)
            rc = elsa_rigid_align(ctx, t->V, Xk, s->X_in, NULL);
    }
    if (!rc && o.mode == ELSA_INTERP_EMBED)
        rc = elsa_embed_plan_alloc(ctx, t, &s->o.embed, &s->emb);
    if (!rc && o.mode == ELSA_INTERP_EMBED && o.plausible)
        rc = plausibility_alloc(ctx, s, X);
    if (!rc && o.mode == ELSA_INTERP_EMBED && o.keyframe_every > 1)
        rc = elsa_embed_reconstructor_alloc(ctx, t, &s->recon);
    if (rc) {
        elsa_interp_free(&s);
        return rc;
    }
    s->seconds_analysis = elsa_now() - t0;
    *out = s;
    return ELSA_OK;
}

double elsa_interp_seconds_analysis(const elsa_interp *s)
{
    return s->seconds_analysis;
}

const double *elsa_interp_input_lengths(const elsa_interp *s, int32_t k)
{
    return s->L_in + (size_t)k * (size_t)s->t->E;
}

const double *elsa_interp_input_bending(const elsa_interp *s, int32_t k)
{
    return s->beta_in + (size_t)k * (size_t)s->t->E;
}

const double *elsa_interp_input_aligned(const elsa_interp *s, int32_t k)
{
    return s->X_in + (size_t)k * 3 * (size_t)s->t->V;
}

int elsa_interp_targets(elsa_context *ctx, elsa_interp *s, const double *w, double *L,
                        double *beta, elsa_interp_frame *rep)
{
    const elsa_topology *t = s->t;
    elsa_combine_info info;
    int rc = elsa_interp_combine(ctx, t->E, s->K, s->Lp, beta ? s->bp : NULL, w, s->o.squared, L,
                                 beta, &info);
    if (rc)
        return rc;
    int32_t n_bad = 0;
    char warning[320] = "";
    /* the check names the first bad edge or face; keep its message */
    if (elsa_mesh_lengths_check(ctx, t, L, &n_bad)) {
        snprintf(warning, sizeof warning, "%s", elsa_context_message(ctx));
        if (!s->o.clamp) {
            if (rep) {
                rep->bad_faces = n_bad;
                rep->clamped_faces = 0;
                snprintf(rep->warning, sizeof rep->warning, "%s", warning);
            }
            return elsa_error(ctx, ELSA_EINPUT, "%s (%d bad; refused: clamping was not asked "
                              "for)", warning, n_bad);
        }
        elsa_context_clear(ctx);
    }
    elsa_clamp_report cr = {0, -1, 0, 0, 0, 0};
    if (n_bad) {
        rc = elsa_interp_clamp(ctx, t, L, s->o.clamp_margin, &cr);
        if (rc)
            return rc;
    }
    if (rep) {
        rep->bad_faces = n_bad ? (cr.bad_faces + cr.nonpositive) : 0;
        rep->clamped_faces = cr.clamped_faces;
        snprintf(rep->warning, sizeof rep->warning, "%s", warning);
    }
    return ELSA_OK;
}

static int path_fits(elsa_context *ctx, const elsa_interp *s, const elsa_interp_path *p)
{
    if (p->K != s->K)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: the path has %d weight%s per frame for %d "
                          "input meshes", p->K, p->K == 1 ? "" : "s", s->K);
    return ELSA_OK;
}

int elsa_interp_check_path(elsa_context *ctx, elsa_interp *s, const elsa_interp_path *p)
{
    int rc = path_fits(ctx, s, p);
    if (rc)
        return rc;
    elsa_interp_totals *T = &s->totals;
    T->clamped_frames = T->clamped_faces = 0;
    T->first_clamped = -1;
    T->first_warning[0] = '\0';
    double *L = elsa_malloc(ctx, (size_t)s->t->E, sizeof(double));
    if (!L)
        return ELSA_ENOMEM;
    for (int32_t i = 0; i < p->n; i++) {
        elsa_interp_frame fr;
        memset(&fr, 0, sizeof fr);
        rc = elsa_interp_targets(ctx, s, p->w + (size_t)i * (size_t)p->K, L, NULL, &fr);
        if (rc) {
            elsa_error_prefix(ctx, "frame %d: ", i);
            break;
        }
        if (!fr.bad_faces)
            continue;
        if (T->first_clamped < 0) {
            T->first_clamped = i;
            snprintf(T->first_warning, sizeof T->first_warning, "%s", fr.warning);
        }
        T->clamped_frames++;
        T->clamped_faces += fr.clamped_faces;
    }
    elsa_free(L);
    return rc;
}

static void totals_start(elsa_interp_totals *T)
{
    elsa_interp_totals t;
    memset(&t, 0, sizeof t);
    t.clamped_frames = T->clamped_frames;
    t.clamped_faces = T->clamped_faces;
    t.first_clamped = T->first_clamped;
    memcpy(t.first_warning, T->first_warning, sizeof t.first_warning);
    t.max_rel_frame = -1;
    t.outside = -1;
    t.outside_frame = -1;
    t.self_intersections = t.input_intersections = -1;
    t.volume_min = INFINITY;
    t.volume_max = -INFINITY;
    *T = t;
}

/* Frame i (made) into the totals. */
static void totals_add(elsa_interp_totals *T, int32_t i, const elsa_interp_frame *fr)
{
    T->frames++;
    if (fr->kind == ELSA_FRAME_KEY && !fr->converged)
        T->not_converged++;
    else if (fr->kind == ELSA_FRAME_KEY && !fr->usable) {
        if (!T->poor)
            snprintf(T->first_poor, sizeof T->first_poor, "frame %d %s", i, fr->unusable);
        T->poor++;
    }
    if (fr->outside > T->outside) {
        T->outside = fr->outside;
        T->outside_frame = i;
    }
    if (fr->self_intersections > T->self_intersections)
        T->self_intersections = fr->self_intersections;
    if (fr->input_intersections > T->input_intersections)
        T->input_intersections = fr->input_intersections;
    T->compromises += fr->compromise;
    if (fr->max_rel > T->max_rel) {
        T->max_rel = fr->max_rel;
        T->max_rel_frame = i;
    }
    T->rms_rel = fmax(T->rms_rel, fr->rms_rel);
    T->rms_rel_edge = fmax(T->rms_rel_edge, fr->rms_rel_edge);
    T->closure_energy = fmax(T->closure_energy, fr->closure_energy);
    if (fr->flipped > 0)
        T->flips += fr->flipped;
    if (!isnan(fr->volume)) {
        T->volume_min = fmin(T->volume_min, fr->volume);
        T->volume_max = fmax(T->volume_max, fr->volume);
    }
    T->seconds += fr->seconds;
}

/* Why a converged key frame is not usable, as elsa_embed_result_usable
 * words it for the frame's final measures. */
static void frame_unusable(elsa_interp_frame *fr)
{
    fr->unusable[0] = '\0';
    if (fr->kind != ELSA_FRAME_KEY || !fr->converged || fr->usable)
        return;
    elsa_embed_result r;
    memset(&r, 0, sizeof r);
    r.converged = fr->converged;
    r.dihedral.stop = fr->stop;
    r.closure_energy = fr->closure_energy;
    r.max_rel = fr->max_rel;
    r.max_rel_edge = fr->max_rel_edge;
    r.outside = fr->outside;
    r.outside_max = fr->outside_max;
    r.self_intersections = fr->self_intersections;
    r.example_intersections = fr->input_intersections;
    elsa_embed_result_usable(&r, fr->unusable, sizeof fr->unusable);
}

const elsa_interp_totals *elsa_interp_sequence_totals(const elsa_interp *s)
{
    return &s->totals;
}

int elsa_interp_withhold(elsa_context *ctx, elsa_interp *s)
{
    if (!s->can_withhold)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: no frame made to withhold");
    const elsa_interp_totals after = s->totals;
    s->totals = s->totals_before;
    s->totals.frames = after.frames;
    s->totals.not_converged = after.not_converged;
    s->totals.poor = after.poor;
    memcpy(s->totals.first_poor, after.first_poor, sizeof after.first_poor);
    s->totals.failed++;
    s->can_withhold = 0;
    return ELSA_OK;
}

int elsa_interp_start(elsa_context *ctx, elsa_interp *s, const elsa_interp_path *p)
{
    int rc = path_fits(ctx, s, p);
    if (!rc)
        rc = elsa_interp_path_check(ctx, p, 1e-9);
    if (rc)
        return rc;
    elsa_interp_path_free(&s->path);
    rc = elsa_interp_path_alloc(ctx, p->n, p->K, &s->path);
    if (rc)
        return rc;
    memcpy(s->path->w, p->w, sizeof(double) * (size_t)p->n * (size_t)p->K);
    s->next = 0;
    s->has_prev = 0;
    s->warm_weight = -1;
    s->has_key = 0;
    s->key_a = -1;
    s->key_b = -1;
    totals_start(&s->totals);
    s->can_withhold = 0;
    return ELSA_OK;
}

static const double *frame_weights(const elsa_interp *s, int32_t i)
{
    return s->path->w + (size_t)i * (size_t)s->K;
}

static int is_key(const elsa_interp *s, int32_t i)
{
    return i % s->o.keyframe_every == 0 || i == s->path->n - 1;
}

/* Volume for closed meshes, NaN otherwise. */
static double frame_volume(const elsa_interp *s, const double *X)
{
    return s->closed ? elsa_mesh_volume(s->t, X) : NAN;
}

static void frame_quality(const elsa_interp *s, const double *X, const double *L,
                          elsa_interp_frame *r)
{
    elsa_embed_length_errors(s->t, X, L, &r->rms_rel, &r->max_rel, &r->rms_rel_edge,
                             &r->max_rel_edge);
    r->volume = frame_volume(s, X);
}

/* X = sum_k w_k X_k of the inputs (aligned to input 0 at alloc). */
static void blend_inputs(const elsa_interp *s, const double *w, double *X)
{
    const size_t V3 = 3 * (size_t)s->t->V;
    for (size_t c = 0; c < V3; c++) {
        double x = 0;
        for (int32_t k = 0; k < s->K; k++)
            x += w[k] * s->X_in[(size_t)k * V3 + c];
        X[c] = x;
    }
}

enum { EXTEND_ROUNDS = 3 }; /* rounds of the extended polish of a poor frame */

typedef struct frame_fit {
    double rms, mx, edge; /* rms_rel, max_rel, per-edge rms */
    int32_t arg;          /* the edge of max_rel */
} frame_fit;

/* Polishes s->X_alt towards frame j's lengths with po, aligns it to Xref and
 * measures it; what names the attempt in errors. */
static int polish_alt(elsa_context *ctx, elsa_interp *s, int32_t j, const double *Xref,
                      const elsa_embed_polish_options *po, const char *what, frame_fit *f)
{
    const elsa_topology *t = s->t;
    int rc = s->polisher ? ELSA_OK : elsa_embed_polisher_alloc(ctx, t, &s->polisher);
    if (!rc)
        rc = elsa_embed_polish(ctx, s->polisher, s->L, s->X_alt, po, NULL);
    if (!rc && s->o.align)
        rc = elsa_rigid_align(ctx, t->V, s->X_alt, Xref, NULL);
    if (rc)
        return elsa_error_prefix(ctx, "frame %d (%s): ", j, what);
    elsa_embed_length_errors(t, s->X_alt, s->L, &f->rms, &f->mx, &f->edge, &f->arg);
    return ELSA_OK;
}

/* The second candidate of a poor key frame j: the vertex-interpolated mesh
 * polished to the frame's lengths s->L and aligned to Xref.  Kept in X (and
 * its angles in beta_out, the next frame's warm start) when it misses no
 * edge by as much (max_rel: flips against a crumpled previous frame are no
 * reason to keep the crumple).  The better of the two, still poor, is
 * polished further. */
static int vertex_candidate(elsa_context *ctx, elsa_interp *s, int32_t j, const double *Xref,
                            double *X, double *beta_out, elsa_embed_result *res,
                            int32_t *flipped, elsa_interp_frame *r)
{
    const elsa_topology *t = s->t;
    const size_t V3 = 3 * (size_t)t->V;
    blend_inputs(s, frame_weights(s, j), s->X_alt);
    /* twice the embedder's polish steps: the blend starts far from the
     * frame's lengths */
    elsa_embed_polish_options po = s->o.embed.polish;
    po.max_iterations *= 2;
    frame_fit c, best = {res->rms_rel, res->max_rel, res->rms_rel_edge, res->max_rel_edge};
    int rc = polish_alt(ctx, s, j, Xref, &po, "vertex candidate", &c);
    if (rc)
        return rc;
    r->retried += 4;
    int changed = c.mx < best.mx;
    if (changed) {
        r->retried += 8;
        memcpy(X, s->X_alt, sizeof(double) * V3);
        best = c;
    }
    /* Still short: the polish was cut off while it was still gaining, so
     * polish the better of the two further, in rounds while a round lowers
     * max_rel by a tenth (at most EXTEND_ROUNDS), each on a copy: the polish
     * lowers the sum of squares, and max_rel, the measure kept, can rise. */
    for (int round = 0; round < EXTEND_ROUNDS && !(best.mx <= s->o.embed.retry_threshold);
         round++) {
        memcpy(s->X_alt, X, sizeof(double) * V3);
        rc = polish_alt(ctx, s, j, Xref, &po, "extended polish", &c);
        if (rc)
            return rc;
        if (round == 0)
            r->retried += 16;
        if (!(c.mx < best.mx))
            break;
        if (!(r->retried & 32))
            r->retried += 32;
        memcpy(X, s->X_alt, sizeof(double) * V3);
        const double gain = c.mx / best.mx;
        best = c;
        changed = 1;
        if (gain > 0.9)
            break;
    }
    if (!changed)
        return ELSA_OK;
    *flipped = elsa_embed_flipped_faces(t, X, Xref);
    elsa_mesh_bending_angles(t, X, beta_out);
    elsa_mesh_corner_angles(t, s->L, s->theta);
    res->closure_energy = elsa_embed_closure_energy(t, s->theta, beta_out, NULL);
    res->rms_rel = best.rms;
    res->max_rel = best.mx;
    res->rms_rel_edge = best.edge;
    res->max_rel_edge = best.arg;
    res->polished = 1;
    return ELSA_OK;
}

/* A frame as a target of the inputs (embed/target.h): the bending targets
 * are the combined input angles (s->bc), the starts the warm guess in
 * beta_out (with the previous frame's positions Xref) and the inputs; the
 * output angles go to beta_out. */
static int target_frame(elsa_context *ctx, elsa_interp *s, const double *Xref, double *beta_out,
                        double *X, elsa_embed_result *res)
{
    memcpy(s->beta, beta_out, sizeof(double) * (size_t)s->t->E);
    s->starts[0].beta = s->beta;
    s->starts[0].X = Xref;
    s->starts[0].name = s->has_prev ? "previous frame" : "first input";
    s->starts[0].shell = s->has_prev;
    elsa_embed_target T;
    elsa_embed_examples_target(s->examples, s->L, s->bc, Xref, &T);
    T.n_starts = s->K + 1;
    T.starts = s->starts;
    /* the compromise of a frame near the last starts at the last one's
     * weight: the levels above it were passed already */
    elsa_embed_target_options to = s->o.target;
    if (s->has_prev && s->warm_weight >= 0)
        to.shell_weight = fmax(s->warm_weight, to.shell_weight_min);
    int rc = elsa_embed_plan_embed_target(ctx, s->emb, &T, &to, X, res);
    if (!rc) {
        elsa_mesh_bending_angles(s->t, X, beta_out);
        s->warm_weight = res->compromise ? res->bending_weight : -1;
    }
    return rc;
}

/* The frame report of a target frame j. */
static void frame_report(const elsa_interp *s, int32_t j, const double *X, const double *Xref,
                         const elsa_embed_result *res, elsa_interp_frame *r)
{
    r->index = j;
    r->kind = ELSA_FRAME_KEY;
    r->closure_energy = res->closure_energy;
    r->rms_rel = res->rms_rel;
    r->max_rel = res->max_rel;
    r->rms_rel_edge = res->rms_rel_edge;
    r->max_rel_edge = res->max_rel_edge;
    r->flipped = elsa_embed_flipped_faces(s->t, X, Xref);
    r->align_rms = res->align_rms;
    r->volume = frame_volume(s, X);
    r->converged = res->converged;
    r->stop = res->dihedral.stop;
    r->iterations = res->dihedral.iterations;
    r->polished = res->polished;
    r->outside = res->outside;
    r->outside_max = res->outside_max;
    r->self_intersections = res->self_intersections;
    r->input_intersections = res->example_intersections;
    r->compromise = res->compromise;
    r->usable = elsa_embed_result_usable(res, NULL, 0);
}

/* Embeds frame j into X (aligned to Xref), its output angles into beta_out
 * and its combined input angles into bc_out; warm start from the last
 * embedded frame (beta_a, bc_a) when there is one. */
static int embed_frame(elsa_context *ctx, elsa_interp *s, int32_t j, const double *Xref,
                       double *X, double *beta_out, double *bc_out, elsa_interp_frame *r)
{
    const elsa_topology *t = s->t;
    double t0 = elsa_now();
    int rc = elsa_interp_targets(ctx, s, frame_weights(s, j), s->L, s->bc, r);
    if (rc)
        return elsa_error_prefix(ctx, "frame %d: ", j);
    /* A frame that is one of the inputs starts from that input's own angles
     * (an exact solution), so sequences end exactly at their inputs. */
    const double *w = frame_weights(s, j);
    int32_t unit = -1;
    for (int32_t k = 0; k < s->K; k++)
        if (w[k] == 1) {
            unit = k;
        } else if (w[k] != 0) {
            unit = -1;
            break;
        }
    /* The warm guess (PREDICT or PREVIOUS) into s->scratch; the primary
     * guess into beta_out: the combined angles for the first frame, an input
     * frame, NONE and ANCHORED, else the warm guess.  beta_out and bc_out may
     * be beta_a and bc_a themselves: elementwise. */
    int cold_primary = unit >= 0 || !s->has_key || s->o.warm == ELSA_WARM_NONE ||
                       s->o.warm == ELSA_WARM_ANCHORED;
    for (int32_t e = 0; e < t->E; e++) {
        double warm = NAN;
        if (s->has_key && !isnan(s->bc[e]))
            warm = s->o.warm == ELSA_WARM_PREVIOUS
                       ? s->beta_a[e]
                       : s->beta_a[e] + remainder(s->bc[e] - s->bc_a[e], 2 * M_PI);
        s->scratch[e] = warm;
        beta_out[e] = cold_primary || isnan(s->bc[e]) ? s->bc[e] : warm;
        bc_out[e] = s->bc[e];
    }
    elsa_embed_result res;
    if (s->o.plausible && unit < 0) {
        rc = target_frame(ctx, s, Xref, beta_out, X, &res);
        if (rc)
            return elsa_error_prefix(ctx, "frame %d: ", j);
        frame_report(s, j, X, Xref, &res, r);
        r->seconds = elsa_now() - t0;
        return ELSA_OK;
    }
    rc = elsa_embed_plan_embed(ctx, s->emb, s->L, beta_out, Xref, X, &res);
    if (rc)
        return elsa_error_prefix(ctx, "frame %d: ", j);
    int32_t flipped = elsa_embed_flipped_faces(t, X, Xref);
    int alternative = unit < 0 && s->has_key && s->o.warm != ELSA_WARM_NONE;
    r->retried = 0;
    if (alternative && flipped > 0 && s->o.retry_cold) {
        /* The primary guess led to faces flipped against the previous frame
         * (a dent, or a jump to another branch): try the other guess (warm
         * primary: the frame's own combined angles; ANCHORED: the warm guess)
         * and keep whichever flips fewer faces (then the smaller max_rel). */
        elsa_embed_result res2;
        memcpy(s->beta, cold_primary ? s->scratch : s->bc, sizeof(double) * (size_t)t->E);
        rc = elsa_embed_plan_embed(ctx, s->emb, s->L, s->beta, Xref, s->X_alt, &res2);
        if (rc)
            return elsa_error_prefix(ctx, "frame %d (cold retry): ", j);
        int32_t flipped2 = elsa_embed_flipped_faces(t, s->X_alt, Xref);
        r->retried = 1;
        if (flipped2 < flipped || (flipped2 == flipped && res2.max_rel < res.max_rel)) {
            r->retried = 2;
            res = res2;
            flipped = flipped2;
            memcpy(X, s->X_alt, sizeof(double) * 3 * (size_t)t->V);
            memcpy(beta_out, s->beta, sizeof(double) * (size_t)t->E);
        }
    }
    /* Far from the inputs a warm-started sequence can slide, frame by
     * frame, into a worse branch while the floor stays low (bench_interp):
     * a poor frame also tries the vertex-
     * interpolated mesh, polished, and the next frame starts from it. */
    if (unit < 0 && s->o.embed.retry_threshold > 0 && res.max_rel > s->o.embed.retry_threshold) {
        rc = vertex_candidate(ctx, s, j, Xref, X, beta_out, &res, &flipped, r);
        if (rc)
            return rc;
    }
    r->index = j;
    r->kind = ELSA_FRAME_KEY;
    r->closure_energy = res.closure_energy;
    r->rms_rel = res.rms_rel;
    r->max_rel = res.max_rel;
    r->rms_rel_edge = res.rms_rel_edge;
    r->max_rel_edge = res.max_rel_edge;
    r->flipped = flipped;
    r->align_rms = res.align_rms;
    r->volume = frame_volume(s, X);
    r->converged = res.converged;
    r->stop = res.dihedral.stop;
    r->iterations = res.dihedral.iterations;
    r->polished = res.polished;
    r->outside = -1;
    r->self_intersections = r->input_intersections = -1;
    r->compromise = 0;
    r->usable = res.converged && res.max_rel <= ELSA_EMBED_MAX_REL_USABLE;
    r->seconds = elsa_now() - t0;
    return ELSA_OK;
}

/* The bending angles of fill frame i between key frames a and b. */
static int fill_frame(elsa_context *ctx, elsa_interp *s, int32_t i, double *X,
                      elsa_interp_frame *r)
{
    const elsa_topology *t = s->t;
    double t0 = elsa_now();
    int rc = elsa_interp_targets(ctx, s, frame_weights(s, i), s->L, NULL, r);
    if (rc)
        return elsa_error_prefix(ctx, "frame %d: ", i);
    double sb = (double)(i - s->key_a) / (double)(s->key_b - s->key_a);
    double w[2] = {1 - sb, sb};
    const double *Lk[2] = {s->L, s->L}, *bk[2] = {s->beta_a, s->beta_b};
    rc = elsa_interp_combine(ctx, t->E, 2, Lk, bk, w, 0, s->scratch, s->beta, NULL);
    if (!rc)
        rc = elsa_embed_reconstruct(ctx, s->recon, s->L, s->beta, X, NULL);
    /* the reconstruction of interpolated angles misses the frame's own
     * lengths where the key frames bend differently: polish it as the
     * embedder would (positions only, no closure solve) */
    double mx = 0;
    if (!rc && s->o.polish_fill) {
        elsa_embed_length_errors(t, X, s->L, NULL, &mx, NULL, NULL);
        if (mx > s->o.embed.polish_threshold) {
            if (!s->polisher)
                rc = elsa_embed_polisher_alloc(ctx, t, &s->polisher);
            if (!rc)
                rc = elsa_embed_polish(ctx, s->polisher, s->L, X, &s->o.embed.polish, NULL);
            r->polished = !rc;
        }
    }
    /* a fill frame still far off tries the vertex candidate as key frames do */
    if (!rc && s->o.polish_fill && s->o.embed.retry_threshold > 0) {
        elsa_embed_result fr;
        memset(&fr, 0, sizeof fr);
        elsa_embed_length_errors(t, X, s->L, &fr.rms_rel, &fr.max_rel, &fr.rms_rel_edge,
                                 &fr.max_rel_edge);
        int32_t fl = 0; /* r->flipped is measured below, after the choice */
        if (fr.max_rel > s->o.embed.retry_threshold)
            rc = vertex_candidate(ctx, s, i, s->X_prev, X, s->beta, &fr, &fl, r);
        if (rc)
            return rc;
    }
    if (!rc && s->o.align)
        rc = elsa_rigid_align(ctx, t->V, X, s->X_prev, &r->align_rms);
    if (rc)
        return elsa_error_prefix(ctx, "frame %d: ", i);
    for (int32_t k = 0; k < 3 * t->V; k++)
        if (!isfinite(X[k]))
            return elsa_error(ctx, ELSA_ENUMERIC, "frame %d: reconstruction produced a "
                              "non-finite position (vertex %d)", i, k / 3);
    r->index = i;
    r->kind = ELSA_FRAME_FILL;
    elsa_mesh_corner_angles(t, s->L, s->theta);
    r->closure_energy = elsa_embed_closure_energy(t, s->theta, s->beta, NULL);
    frame_quality(s, X, s->L, r);
    r->flipped = elsa_embed_flipped_faces(t, X, s->X_prev);
    if (!s->o.align)
        r->align_rms = -1;
    r->converged = 1;
    r->stop = -1;
    r->seconds = elsa_now() - t0;
    return ELSA_OK;
}

static int vertex_frame(elsa_context *ctx, elsa_interp *s, int32_t i, double *X,
                        elsa_interp_frame *r)
{
    const elsa_topology *t = s->t;
    double t0 = elsa_now();
    const double *w = frame_weights(s, i);
    int rc = elsa_interp_targets(ctx, s, w, s->L, NULL, r);
    if (rc)
        return elsa_error_prefix(ctx, "frame %d: ", i);
    blend_inputs(s, w, X);
    r->index = i;
    r->kind = ELSA_FRAME_VERTEX;
    elsa_mesh_corner_angles(t, s->L, s->theta);
    elsa_mesh_bending_angles(t, X, s->beta);
    r->closure_energy = elsa_embed_closure_energy(t, s->theta, s->beta, NULL);
    frame_quality(s, X, s->L, r);
    r->flipped = elsa_embed_flipped_faces(t, X, s->has_prev ? s->X_prev : s->X_in);
    r->align_rms = -1;
    r->converged = 1;
    r->stop = -1;
    r->seconds = elsa_now() - t0;
    return ELSA_OK;
}

/* The report of frame i before it is made: nothing measured yet. */
static elsa_interp_frame frame_start(int32_t i)
{
    elsa_interp_frame r;
    memset(&r, 0, sizeof r);
    r.index = i;
    r.flipped = -1;
    r.align_rms = -1;
    r.volume = NAN;
    r.stop = -1;
    r.outside = -1;
    r.self_intersections = r.input_intersections = -1;
    r.usable = 1;
    return r;
}

int elsa_interp_next(elsa_context *ctx, elsa_interp *s, double *X, double *L,
                     elsa_interp_frame *rep)
{
    if (!s->path)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: no sequence started");
    if (s->next >= s->path->n)
        return elsa_error(ctx, ELSA_EUSAGE, "interp: all %d frame%s produced", s->path->n,
                          s->path->n == 1 ? "" : "s");
    const elsa_topology *t = s->t;
    const size_t E = (size_t)t->E, V3 = 3 * (size_t)t->V;
    int32_t i = s->next++;
    elsa_interp_frame r = frame_start(i);
    const double *Xref = s->has_prev ? s->X_prev : s->X_in;
    int rc = ELSA_OK;
    if (s->o.mode == ELSA_INTERP_VERTEX) {
        rc = vertex_frame(ctx, s, i, X, &r);
    } else if (s->o.keyframe_every == 1) {
        rc = embed_frame(ctx, s, i, Xref, X, s->beta_a, s->bc_a, &r);
        if (!rc)
            s->has_key = 1;
    } else if (is_key(s, i) && s->key_b != i) {
        /* a key frame reached without fills before it (frame 0) */
        rc = embed_frame(ctx, s, i, Xref, X, s->beta_a, s->bc_a, &r);
        if (!rc) {
            s->has_key = 1;
            s->key_a = i;
        }
    } else if (is_key(s, i)) {
        /* the pending key frame, embedded earlier: realign it to the previous frame */
        double t0 = elsa_now();
        memcpy(X, s->X_b, sizeof(double) * V3);
        r = s->rep_b;
        if (s->o.align && s->has_prev)
            rc = elsa_rigid_align(ctx, t->V, X, s->X_prev, &r.align_rms);
        if (s->has_prev)
            r.flipped = elsa_embed_flipped_faces(t, X, s->X_prev);
        r.seconds += elsa_now() - t0;
        memcpy(s->beta_a, s->beta_b, sizeof(double) * E);
        memcpy(s->bc_a, s->bc_b, sizeof(double) * E);
        s->key_a = i;
        s->key_b = -1;
    } else {
        int32_t b = (i / s->o.keyframe_every + 1) * s->o.keyframe_every;
        if (b > s->path->n - 1)
            b = s->path->n - 1;
        if (s->key_b != b) {
            /* embed the next key frame now, warm-started from key frame a */
            memset(&s->rep_b, 0, sizeof s->rep_b);
            rc = embed_frame(ctx, s, b, s->X_prev, s->X_b, s->beta_b, s->bc_b, &s->rep_b);
            if (!rc)
                s->key_b = b;
        }
        if (!rc)
            rc = fill_frame(ctx, s, i, X, &r);
    }
    s->can_withhold = 0;
    if (rc) {
        s->totals.failed += rc == ELSA_ENUMERIC;
        if (rep)
            *rep = r;
        return rc;
    }
    frame_unusable(&r);
    s->totals_before = s->totals;
    s->can_withhold = 1;
    totals_add(&s->totals, i, &r);
    memcpy(s->X_prev, X, sizeof(double) * V3);
    s->has_prev = 1;
    if (L) /* the targets of this frame (recomputed: cheap, E K operations) */
        rc = elsa_interp_targets(ctx, s, frame_weights(s, i), L, NULL, NULL);
    if (rep)
        *rep = r;
    return rc;
}
