/* elsa interp: paths in weight space -- the weights of every frame of a
 * sequence combining K input meshes (interp/combine.h).
 *
 * A path is an elsa_interp_path: n frames of K weights each, row-major
 * (frame i's weights at w[K i .. K i + K - 1]), every row summing to 1 (to
 * rounding; the constructors renormalise).  Weights may be negative or
 * exceed 1: that extrapolates (interp/clamp.h deals with lengths that leave
 * the triangle inequalities).
 *
 * The paths (the paper's Figs. 4 and 5):
 *  - linear: two meshes A, B; w = (1 - t, t) with t running from t0 to t1 in
 *    n equal steps, both ends included (t0 = 0, t1 = 1: from A to B).
 *  - bilinear: four meshes A, B, C, D at the corners (0,0), (1,0), (0,1),
 *    (1,1) of the unit square; w = ((1-u)(1-v), u(1-v), (1-u)v, uv) at
 *    (u, v) = c + r (cos phi, sin phi), phi = phase + 2 pi i / n: a closed
 *    loop of n frames (the start is not repeated).  The default circle
 *    (c = (0.5, 0.5), r = 0.5) is the one inscribed in the square; r > 0.5
 *    leaves it (extrapolation).
 *  - spline: three meshes; a closed uniform Catmull-Rom spline through m >= 3
 *    barycentric points P_0 .. P_{m-1} (each 3 weights summing to 1), frame
 *    i at spline parameter s = m i / n (segment floor(s), so frame n i / m
 *    lands exactly on P_i when m divides n).  Catmull-Rom blends are affine,
 *    so every frame's weights sum to 1; the spline passes through every
 *    P_j and may overshoot between them (then weights go negative).
 *  - explicit: any n x K table (elsa_interp_path_csv reads one).
 */
#ifndef ELSA_INTERP_PATH_H
#define ELSA_INTERP_PATH_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_interp_path {
    int32_t n;   /* frames */
    int32_t K;   /* inputs (weights per frame) */
    double *w;   /* n x K, row-major */
} elsa_interp_path;

/* An n x K path with every weight zero (fill w yourself).  n >= 1, K >= 1.
 * Every constructor here sets *out to a new path, freed by the caller with
 * elsa_interp_path_free.  Errors: ELSA_EUSAGE (n or K < 1), ELSA_ENOMEM;
 * the same for the constructors below, besides their own. */
ELSA_API int elsa_interp_path_alloc(elsa_context *ctx, int32_t n, int32_t K,
                                    elsa_interp_path **out);

/* Frees *p and sets *p = NULL; NULL-safe. */
ELSA_API void elsa_interp_path_free(elsa_interp_path **p);

/* Linear path between two meshes, t from t0 to t1 in n >= 2 frames (n = 1:
 * the single frame t0).  ELSA_EUSAGE for n < 1 or non-finite t0, t1;
 * ELSA_ENOMEM. */
ELSA_API int elsa_interp_path_linear(elsa_context *ctx, int32_t n, double t0, double t1,
                                     elsa_interp_path **out);

/* The bilinear weights w[4] of the point (u, v) of the unit square. */
ELSA_API void elsa_interp_bilinear_weights(double u, double v, double w[4]);

/* Bilinear path on four meshes along the circle of centre (cu, cv) and
 * radius r (>= 0), n >= 1 frames from angle phase (radians) round the loop.
 * ELSA_EUSAGE for n < 1, r < 0 or a non-finite argument; ELSA_ENOMEM. */
ELSA_API int elsa_interp_path_bilinear(elsa_context *ctx, int32_t n, double cu, double cv,
                                       double r, double phase, elsa_interp_path **out);

/* Closed Catmull-Rom spline through m >= 3 barycentric points P (m x 3,
 * row-major, each row summing to 1 to 1e-9), n >= 1 frames.  ELSA_EUSAGE
 * naming the point for a bad row, for m < 3 or n < 1; ELSA_ENOMEM. */
ELSA_API int elsa_interp_path_spline(elsa_context *ctx, int32_t n, int32_t m, const double *P,
                                     elsa_interp_path **out);

/* The point of that spline at parameter s (in [0, m), periodic) into w[3]. */
ELSA_API void elsa_interp_spline_point(int32_t m, const double *P, double s, double w[3]);

/* Reads a weights table from a CSV file: one frame per line, K
 * comma-separated numbers (spaces around them allowed); an optional first
 * line that is not numeric is taken as a header; blank lines and lines
 * starting with '#' are skipped; CRLF accepted.  Every row must have K
 * fields, finite numbers, summing to 1 within 1e-6 (then renormalised
 * exactly).  Errors: ELSA_EUSAGE (K < 1), ELSA_EIO (cannot open: "<path>:
 * cannot open: ..."; a read error), ELSA_EINPUT naming the file and line
 * ("w.csv: line 4: 3 weights, expected 2"; "... weights sum to 0.9, not 1";
 * "... 'x' is not a number"; a weight not finite; "no rows"; too many rows),
 * ELSA_ENOMEM. */
ELSA_API int elsa_interp_path_csv(elsa_context *ctx, const char *path, int32_t K,
                                  elsa_interp_path **out);

/* Checks every row of p sums to 1 within tol; ELSA_EUSAGE naming the frame. */
ELSA_API int elsa_interp_path_check(elsa_context *ctx, const elsa_interp_path *p, double tol);

#ifdef __cplusplus
}
#endif
#endif
