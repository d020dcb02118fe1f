/* elsa interp: sequences of in-between meshes -- K >= 1 input meshes of one
 * connectivity (usually 2 or more; with K = 1 every frame targets the
 * input's own lengths), a path of weights (interp/path.h), one mesh per
 * frame.
 *
 * Frame i's targets are the combination of the inputs' edge lengths with the
 * path's weights w_i (interp/combine.h; squared lengths with opts.squared),
 * and its initial guess the combination of their bending angles (circularly
 * unwrapped).  Targets that leave the triangle inequalities (extrapolation)
 * are refused (ELSA_EINPUT naming the frame and the face) or clamped
 * (interp/clamp.h) as opts.clamp says.
 *
 * Modes:
 *  - embed (default): every frame's targets are embedded with ONE
 *    elsa_embed_plan (analysis and factorisations reused across frames).  The
 *    dihedral solve of frame i starts from frame i-1's output bending angles
 *    (warm start; opts.warm) and the result is rigidly aligned to frame i-1's
 *    mesh, so the sequence neither drifts nor spins.  Frame 0 is aligned to
 *    the first input.  A frame whose weights pick one input exactly (a unit
 *    vector) starts from that input's own angles instead: the input is an
 *    exact solution, so a sequence begins and ends at its inputs.
 *  - key frames (opts.keyframe_every = k > 1): only frames 0, k, 2k, ... and
 *    the last are embedded (warm-started from the previous key frame);
 *    the frames between two key frames a < b get the bending angles
 *    interpolated (on the circle) between the two key frames' output angles,
 *    with s = (i - a) / (b - a), and their own target lengths, and are made
 *    by the linear reconstruction alone (embed/reconstruct.h, no closure
 *    solve, no polish) and aligned to the previous frame.  For a linear path
 *    without squared lengths the frame's targets are exactly the
 *    interpolation of the key frames' targets.
 *  - vertex (opts.mode = ELSA_INTERP_VERTEX, for comparison): inputs 1..K-1
 *    rigidly aligned to input 0 once, then X_i = sum_k w_ik X_k exactly; no
 *    per-frame alignment.
 *
 * Quality of every frame is measured against that frame's targets (DESIGN.md
 * section 4, the paper's Fig. 12), in every mode.
 *
 * Usage: elsa_interp_alloc, then elsa_interp_start(path), then
 * elsa_interp_next once per frame (frames come out in order, 0..n-1).
 */
#ifndef ELSA_INTERP_SEQUENCE_H
#define ELSA_INTERP_SEQUENCE_H

#include "embed/embedder.h"
#include "embed/target.h"
#include "interp/clamp.h"
#include "interp/path.h"

#ifdef __cplusplus
extern "C" {
#endif

enum elsa_interp_mode {
    ELSA_INTERP_EMBED = 0,  /* edge-length interpolation (default) */
    ELSA_INTERP_VERTEX = 1  /* linear interpolation of aligned positions */
};

enum elsa_interp_warm {
    ELSA_WARM_PREDICT = 0,  /* previous frame's output angles plus the change of
                               the combined input angles between the two frames
                               (default: tracks the inputs' own flex on open
                               meshes, where lengths leave a family of shapes) */
    ELSA_WARM_PREVIOUS = 1, /* previous frame's output angles as they are */
    ELSA_WARM_NONE = 2,     /* every frame from the combined input angles (cold) */
    ELSA_WARM_ANCHORED = 3  /* from the combined angles; when that flips faces
                               against the previous frame, again from the
                               PREDICT guess, keeping the one with fewer flips
                               (no drift along soft modes, no jumps) */
};

typedef struct elsa_interp_options {
    int mode;               /* enum elsa_interp_mode, default EMBED */
    int squared;            /* combine squared lengths (default 0) */
    int32_t keyframe_every; /* embed every k-th frame (default 1: all) */
    int warm;               /* enum elsa_interp_warm, default PREDICT */
    int clamp;              /* 0: refuse bad targets (default); 1: clamp them */
    double clamp_margin;    /* interp/clamp.h margin, default 1e-3 */
    int align;              /* align each frame to the previous (default 1) */
    int retry_cold;         /* when a frame flips faces against the previous
                               frame, embed it again from the other guess (warm
                               modes: its own combined angles; ANCHORED: the
                               PREDICT guess) and keep the result with fewer
                               flips (default 1) */
    int polish_fill;        /* key-frame mode: polish the reconstructed fill
                               frames to their own lengths (embed/polish.h)
                               when max_rel exceeds embed.polish_threshold
                               (default 1) */
    int plausible;          /* embed mode: every frame that is not an input is a
                               target of the inputs (embed/target.h): started
                               from the better of the warm guess and the
                               inputs' own angles, an elastic-shell compromise
                               where its lengths cannot be met, judged by the
                               inputs' bending range and self-intersections
                               (default 1; 0: the plain embedder with the
                               retries below) */
    elsa_embed_target_options target; /* its options (embed/target.h) */
    elsa_embed_options embed; /* the embedder's options (embed/embedder.h);
                                 the default differs from the embedder's in
                                 dihedral.initial_damping = 1e-6 (warm starts
                                 are close: fewer damped steps) */
} elsa_interp_options;

/* The documented defaults. */
ELSA_API elsa_interp_options elsa_interp_options_default(void);

enum elsa_frame_kind {
    ELSA_FRAME_KEY = 0,    /* embedded (closure solve + reconstruction + polish) */
    ELSA_FRAME_FILL = 1,   /* reconstruction from interpolated key-frame angles
                              (+ polish, see polish_fill) */
    ELSA_FRAME_VERTEX = 2  /* vertex interpolation */
};

typedef struct elsa_interp_frame {
    int32_t index;          /* frame number 0..n-1 */
    int kind;               /* enum elsa_frame_kind */
    double closure_energy;  /* key: the dihedral solve's (the paper's Table 1);
                               fill: of the interpolated angles; vertex: of the
                               mesh's own angles -- all with the target corners */
    double rms_rel, max_rel, rms_rel_edge; /* against this frame's targets */
    int32_t max_rel_edge;
    int32_t flipped;        /* faces flipped against the previous frame (frame 0:
                               against input 0) */
    double volume;          /* signed volume (closed meshes), NaN when open */
    double align_rms;       /* RMS distance to the previous frame after alignment */
    int32_t bad_faces;      /* target faces outside the triangle inequalities */
    int32_t clamped_faces;  /* of them, faces clamped (opts.clamp) */
    int converged;          /* key: the embedding converged (embed/embedder.h,
                               embed/target.h); else 1 */
    int stop;               /* key: enum elsa_embed_stop_reason; else -1 */
    int iterations;         /* key: dihedral steps; else 0 */
    int polished;           /* key or fill: the polish ran */
    int retried;            /* key (fill: only the +4/+8): 0 no retry, 1 retried with the other guess
                               and kept the first result, 2 kept the retry's;
                               +4 when the result missed an edge by more than
                               embed.retry_threshold and the vertex-
                               interpolated mesh, polished, was tried, +8 when
                               that was kept (its max_rel was lower), +16 when
                               the better of the two still missed by more and
                               was polished further (rounds of twice the steps,
                               up to 3, while a round lowers max_rel by a
                               tenth), +32 when a round was kept */
    double outside;         /* key frames of a plausible sequence: the fraction of
                               interior edges bent outside the inputs' range
                               (embed/plausibility.h); else -1 */
    int64_t self_intersections;  /* its intersecting face pairs (-1: not measured) */
    int64_t input_intersections; /* the most any input has (-1: not measured) */
    double outside_max;     /* the bound outside was judged by */
    int compromise;         /* the elastic-shell compromise made it */
    int usable;             /* elsa_embed_result_usable of a key frame (else 1) */
    double seconds;         /* wall time spent on this frame */
    char warning[320];      /* "" or the first triangle-inequality violation */
    char unusable[256];     /* a converged key frame that is not usable: why, in
                               elsa_embed_result_usable's words; else "" */
} elsa_interp_frame;

/* The totals of a sequence.  The target fields are filled by
 * elsa_interp_check_path; the frame fields by every elsa_interp_next since
 * elsa_interp_start (which resets them), over every frame it made (ELSA_OK)
 * and every solve that broke down (ELSA_ENUMERIC). */
typedef struct elsa_interp_totals {
    /* targets */
    int32_t clamped_frames;   /* frames with targets outside the triangle
                                 inequalities (clamped) */
    int32_t clamped_faces;    /* faces clamped, over all frames */
    int32_t first_clamped;    /* the first such frame, -1 if none */
    char first_warning[320];  /* its first violation */
    /* frames */
    int32_t frames;           /* frames made */
    int32_t failed;           /* frames whose solve broke down, and frames
                                 withheld (elsa_interp_withhold) */
    int32_t not_converged;    /* key frames whose closure solve stopped before a
                                 stationary point */
    int32_t poor;             /* converged key frames that are not usable */
    char first_poor[320];     /* "frame i <why>" of the first poor frame, or "" */
    /* the measures below are of the frames made and not withheld */
    double max_rel;           /* the largest max_rel ... */
    int32_t max_rel_frame;    /* ... and its frame (-1: none) */
    double rms_rel, rms_rel_edge, closure_energy; /* maxima over the frames */
    int32_t flips;            /* flipped faces, summed over the frames */
    double outside;           /* the largest outside (-1: not measured) ... */
    int32_t outside_frame;    /* ... and its frame (-1: none) */
    int64_t self_intersections, input_intersections; /* maxima (-1: not measured) */
    int32_t compromises;      /* frames made as an elastic-shell compromise */
    double volume_min, volume_max; /* over the frames (closed meshes; +inf and
                                      -inf when none was measured) */
    double seconds;           /* wall time of the frames, summed */
} elsa_interp_totals;

typedef struct elsa_interp elsa_interp;

/* Sets up interpolation of K >= 1 meshes with positions X[k] (V x 3 each,
 * all of topology t; t and X are copied or read here only, except t, which
 * is kept by reference and must outlive the object).  Computes the inputs'
 * lengths and bending angles, aligns the inputs for vertex mode, and (embed
 * mode) analyses the topology once for the embedder (and, with key frames,
 * the reconstructor).  opts may be NULL.  Errors: ELSA_EUSAGE (bad
 * options), ELSA_EINPUT (an input with a zero-length edge, named), the
 * embedder's errors, ELSA_ENOMEM. */
ELSA_API int elsa_interp_alloc(elsa_context *ctx, const elsa_topology *t, int32_t K,
                               const double *const *X, const elsa_interp_options *opts,
                               elsa_interp **out);

/* Frees *s, sets *s = NULL; NULL-safe. */
ELSA_API void elsa_interp_free(elsa_interp **s);

/* The targets of one weight vector w (K weights summing to 1): lengths L
 * (E) and the combined bending angles beta (E, NaN on the boundary; may be
 * NULL), refused or clamped per the options; rep (may be NULL) receives
 * bad_faces, clamped_faces and warning.  Errors: ELSA_EUSAGE (weights),
 * ELSA_EINPUT ("face f (a b c): side ... violates the triangle inequality"
 * when refused). */
ELSA_API int elsa_interp_targets(elsa_context *ctx, elsa_interp *s, const double *w, double *L,
                                 double *beta, elsa_interp_frame *rep);

/* Forms the targets of every frame of path p (p->K must equal K) without
 * embedding any, so that a refused frame is found before the first is made,
 * and fills the target fields of the totals (elsa_interp_sequence_totals).
 * Errors: ELSA_EUSAGE (p->K), those of elsa_interp_targets with the message
 * prefixed "frame i: ". */
ELSA_API int elsa_interp_check_path(elsa_context *ctx, elsa_interp *s,
                                    const elsa_interp_path *p);

/* Starts a sequence along path p (p->K must equal K; p is copied) and resets
 * the frame fields of the totals.  Errors: ELSA_EUSAGE. */
ELSA_API int elsa_interp_start(elsa_context *ctx, elsa_interp *s, const elsa_interp_path *p);

/* Produces the next frame: its positions X (V x 3), rep (may be NULL) and,
 * when L is non-NULL, its target lengths (E).  Returns ELSA_OK, ELSA_EUSAGE
 * after the last frame or before start, ELSA_EINPUT for refused targets
 * (the message names the frame and face; the sequence may be continued
 * with the next frame), ELSA_ENUMERIC when a solve broke down. */
ELSA_API int elsa_interp_next(elsa_context *ctx, elsa_interp *s, double *X, double *L,
                              elsa_interp_frame *rep);

/* The totals of the sequence so far (owned by s: valid until the next call
 * on s). */
ELSA_API const elsa_interp_totals *elsa_interp_sequence_totals(const elsa_interp *s);

/* Withholds the frame the last elsa_interp_next made (a caller that does
 * not use it, e.g. one that stops at the first frame that is not usable):
 * its measures leave the totals, it stays counted as not converged or
 * poor, and it counts as failed.  Errors: ELSA_EUSAGE when the last call
 * made no frame or it was withheld already. */
ELSA_API int elsa_interp_withhold(elsa_context *ctx, elsa_interp *s);

/* Seconds spent in the one-time analysis at elsa_interp_alloc. */
ELSA_API double elsa_interp_seconds_analysis(const elsa_interp *s);

/* The inputs' lengths (E) and bending angles (E) of input k (0 <= k < K,
 * not checked), and its positions aligned to input 0 (V x 3; input 0 itself
 * as given).  The arrays are owned by s (borrowed: valid until
 * elsa_interp_free, not to be freed by the caller). */
ELSA_API const double *elsa_interp_input_lengths(const elsa_interp *s, int32_t k);
ELSA_API const double *elsa_interp_input_bending(const elsa_interp *s, int32_t k);
ELSA_API const double *elsa_interp_input_aligned(const elsa_interp *s, int32_t k);

#ifdef __cplusplus
}
#endif
#endif
