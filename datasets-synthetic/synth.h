/* elsa synth: synthetic mesh sets whose truth is known.
 *
 * Every generator returns an elsa_synth_set: n meshes that share ONE
 * connectivity (V vertices, F triangles, consistently oriented, outward
 * normals on closed shapes, passing elsa_topology_alloc), a name per mesh and
 * a table of labels (string values, numeric ones printed with %.17g so they
 * parse back exactly).  Positions are produced per mesh with
 * elsa_synth_set_positions(), so sets larger than memory (600 faces of 58k
 * vertices) stream.
 *
 * Conventions: positions are V x 3 row-major doubles, faces F x 3 int32
 * (as in mesh/mesh.h).  Every generator is deterministic for its seed: it
 * uses the library's elsa_rng (core/rng.h: xoshiro256** seeded through
 * splitmix64, Box-Muller normals), never rand(), so the same options give
 * the same bytes on every machine with IEEE doubles and the same libm.
 *
 * Errors: every fallible function returns ELSA_OK or a negative status with
 * the message in ctx (core/context.h): ELSA_EUSAGE for option values out of
 * range (the message names the option), ELSA_ENOMEM, ELSA_EIO / ELSA_EINPUT
 * for model files (ict) and output files.  On error *out is untouched and
 * nothing stays allocated.
 */
#ifndef ELSA_SYNTH_H
#define ELSA_SYNTH_H

#include <stdint.h>

#include "elsa.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the set ------------------------------------------------------------ */

typedef struct elsa_synth_private elsa_synth_private;

typedef struct elsa_synth_set {
    char kind[32];        /* "faces", "ict", "barbell", ... */
    int32_t n;            /* number of meshes */
    int32_t V, F;         /* the shared connectivity */
    int32_t *faces;       /* F x 3 vertex ids, owned */
    char **names;         /* n names (file names without extension), owned */
    int32_t n_keys;       /* label columns after "name" */
    char **keys;          /* n_keys column names, owned */
    char **values;        /* n x n_keys label strings, row-major, owned */
    int32_t genus;        /* expected genus of every mesh */
    int32_t boundary_loops;/* expected number of boundary loops */
    char note[256];       /* one line on what was generated (sizes, bounds) */
    elsa_synth_private *priv; /* kind-specific state, do not touch */
} elsa_synth_set;

/* Frees *s and sets *s = NULL; NULL-safe. */
void elsa_synth_set_free(elsa_synth_set **s);

/* Positions of mesh i (0 <= i < s->n) into X (V x 3, caller-owned).
 * Errors: ELSA_EUSAGE when i is out of range. */
int elsa_synth_set_positions(elsa_context *ctx, const elsa_synth_set *s, int32_t i, double *X);

/* Mesh i as a new elsa_mesh (*out, free with elsa_mesh_free). */
int elsa_synth_set_mesh(elsa_context *ctx, const elsa_synth_set *s, int32_t i, elsa_mesh **out);

/* The label value of mesh i in column key, or NULL when there is no such
 * column.  Owned by s. */
const char *elsa_synth_set_label(const elsa_synth_set *s, int32_t i, const char *key);

/* Output formats.  PLY is binary little-endian (fast and exact); OBJ and OFF
 * are ASCII with 17 significant digits. */
enum elsa_synth_format { ELSA_SYNTH_PLY = 0, ELSA_SYNTH_OBJ = 1, ELSA_SYNTH_OFF = 2 };

/* "ply", "obj", "off" for a format (also the file extension). */
const char *elsa_synth_format_name(int format);

/* Writes mesh i as DIR/<name>.<ext> through elsa_mesh_write (dir must
 * exist).  Errors: ELSA_EUSAGE (bad i or format), ELSA_EIO, ELSA_ENOMEM. */
int elsa_synth_write_mesh(elsa_context *ctx, const elsa_synth_set *s, int32_t i,
                          const char *dir, int format);

/* Writes DIR/labels.csv: header "name,<key>,...", one row per mesh in set
 * order; fields containing a comma or quote are quoted (RFC 4180).
 * Errors: ELSA_EIO. */
int elsa_synth_write_labels(elsa_context *ctx, const elsa_synth_set *s, const char *dir);

/* ---- faces: open face-like surfaces ------------------------------------- */

enum elsa_synth_expression {
    ELSA_SYNTH_NEUTRAL = 0,
    ELSA_SYNTH_HAPPY = 1,
    ELSA_SYNTH_ANGRY = 2
};

/* "neutral", "happy", "angry"; NULL for an unknown value. */
const char *elsa_synth_expression_name(int expression);
/* The expression with that name, or -1. */
int elsa_synth_expression_parse(const char *name);

/* The true identity of a synthetic face: each drawn N(0, 1) per subject. */
typedef struct elsa_synth_face_params {
    double width;   /* face width: x scaled by 1 + 0.06 width */
    double nose;    /* nose height and length */
    double chin;    /* chin forward and down */
    double cheeks;  /* cheek fullness */
    double brow;    /* brow ridge */
} elsa_synth_face_params;

typedef struct elsa_synth_faces_options {
    uint64_t seed;        /* default 1 */
    int32_t subjects;     /* default 10, 1 .. 100000 */
    int32_t vertices;     /* approximate V, default 10000, 19 .. 200000 (58327 = paper) */
    unsigned expressions; /* bit mask of 1 << elsa_synth_expression, default all three */
    double intensity_min; /* per-subject expression intensity ~ U[min, max], */
    double intensity_max; /* defaults 0.5 and 1.0, 0 <= min <= max <= 2 */
} elsa_synth_faces_options;

elsa_synth_faces_options elsa_synth_faces_options_default(void);

/* Face-like open disks (one boundary loop, genus 0) on a hexagonal lattice
 * (equilateral in the parameter disk, mapped conformally onto a partial
 * ellipsoid, so triangles have no slivers).  V = 3k(k+1)+1 for the k that
 * comes nearest to opts->vertices.  Meshes are ordered subject-major:
 * s0000_neutral, s0000_happy, ..., with labels subject, expression,
 * intensity (0 for neutral), width, nose, chin, cheeks, brow. */
int elsa_synth_faces(elsa_context *ctx, const elsa_synth_faces_options *opts,
                     elsa_synth_set **out);

/* The face of identity p with an expression at an intensity, on the lattice
 * of a set made by elsa_synth_faces (the function that produced its meshes,
 * so labels can be checked against positions).  X is V x 3.
 * Errors: ELSA_EUSAGE when s is not a faces set or expression is unknown. */
int elsa_synth_face_shape(elsa_context *ctx, const elsa_synth_set *s,
                          const elsa_synth_face_params *p, int expression, double intensity,
                          double *X);

/* ---- ict: subjects from the ICT face model ------------------------------ */

typedef struct elsa_synth_ict_options {
    uint64_t seed;        /* default 1 */
    const char *model;    /* elsa's packed model (an HDF5 file, elsa_synth_ict_pack)
                             or the ICT-FaceKit folder of neutral.obj,
                             identityNNN.obj and the expression OBJs; default
                             NULL: elsa_synth_ict_default_model() */
    int32_t subjects;     /* default 10 */
    int32_t identities;   /* identity modes used, default 0 = all found (30) */
    unsigned expressions; /* bit mask, default all three */
    double intensity_min; /* defaults 0.5, 1.0 as for faces */
    double intensity_max;
} elsa_synth_ict_options;

elsa_synth_ict_options elsa_synth_ict_options_default(void);

/* The packed ICT model that ships with elsa (data/ict-face/ict-face.h5 of
 * the source tree, or its installed copy under <datadir>/elsa when that
 * exists). */
const char *elsa_synth_ict_default_model(void);

/* Packs the ICT-FaceKit folder (neutral.obj, identity000.obj, ... and the
 * expression OBJs: every other .obj) into one HDF5 file at path, lossless:
 * the faces as elsa triangulates the quads (fans, /faces [F,3]), the neutral
 * positions (/neutral [V,3]) and each shape's change from it
 * (/identity [K,V,3], /expressions/<name> [V,3]), all int32 millionths
 * (the OBJs' 6 decimals), shuffled and deflated; attributes format
 * ("elsa-ict-face-model"), source, licence, triangulation.  A model read
 * from the file gives the same doubles as from the folder.  Written to a
 * temporary file and renamed.  Errors: ELSA_EIO (folder missing, cannot
 * write), ELSA_EINPUT (a file unreadable, of another connectivity, or a
 * coordinate that is not a whole number of millionths, named with its
 * vertex), ELSA_ENOMEM. */
int elsa_synth_ict_pack(elsa_context *ctx, const char *folder, const char *path);

/* Subject = neutral + sum_i w_i (identity_i - neutral), w_i ~ N(0, 1);
 * happy adds t (mouthSmile_L + mouthSmile_R + cheekSquint_L + cheekSquint_R
 * - 4 neutral), angry adds t (browDown_L/R + noseSneer_L/R + mouthFrown_L/R
 * - 6 neutral), t the subject's intensity.  The quad OBJs are read once each,
 * triangulated as fans (the same for all).  Labels: subject, expression,
 * intensity, w00, w01, ...  Errors: ELSA_EIO when the model or a file is
 * missing (message names it), ELSA_EINPUT when a file is unreadable, damaged
 * or does not share neutral.obj's connectivity, ELSA_EUSAGE when more
 * identities are asked for than the model has. */
int elsa_synth_ict(elsa_context *ctx, const elsa_synth_ict_options *opts, elsa_synth_set **out);

/* Composes a subject from weights w (s's identity count of them; NULL = all
 * zero) with an expression at intensity t, into X (V x 3).
 * Errors: ELSA_EUSAGE when s is not an ict set or expression is unknown. */
int elsa_synth_ict_compose(elsa_context *ctx, const elsa_synth_set *s, const double *w,
                           int expression, double intensity, double *X);

/* Number of identity modes of an ict set (0 for another kind). */
int32_t elsa_synth_ict_identities(const elsa_synth_set *s);

/* ---- closed and open test shapes ---------------------------------------- */

typedef struct elsa_synth_shape_options {
    uint64_t seed;        /* default 1 (used by torus-barrel's diagonals) */
    int32_t vertices;     /* approximate V; default 2500; 12 .. 400000 */
    double angle;         /* bend angle in degrees (arm, bend), default 90, 0 .. 180 */
    int32_t steps;        /* bend: poses from straight to angle, default 2, 2 .. 1000 */
    int open;             /* bend: cut away one cap (one boundary loop), default 0 */
    double stretch;       /* torus-barrel: z scale of the barrel, default 4, > 0 */
} elsa_synth_shape_options;

elsa_synth_shape_options elsa_synth_shape_options_default(void);

/* Barbell: two bulbs joined by a bar, as one tube of rings with a pole at
 * each end.  Four meshes with one connectivity: round_short, round_long,
 * box_short, box_long (round: spheres of radius 1; box: p = 8 rounded cubes;
 * bar radius 0.35, lengths 1.5 and 3).  Bar vertices (neck rings and the
 * rings between) are identical for the same bar length; only the bulbs
 * differ between round and box.  Labels: ends, bar, bar_length.  Genus 0,
 * closed. */
int elsa_synth_barbell(elsa_context *ctx, const elsa_synth_shape_options *opts,
                       elsa_synth_set **out);

/* Arm: a capped cylinder (radius 0.5, cylinder length 10 along x,
 * hemispherical caps) straight; bent at the elbow (x = 0) by opts->angle by
 * linear blend skinning (weights a smoothstep over |x| < 0.5: the joint
 * collapses); and bent by an arc bend of the axis over |x| < 2.5 that keeps
 * the axis length and every cross-section rigid.  The arc bend changes an
 * edge's length by at most  r / rho + (l_max / rho)^2 / 8  relative
 * (r = 0.5, rho = 5 / angle in radians, l_max the longest edge): 0.157 plus a
 * few 1e-4 at 90 degrees; it is exact (to rounding) on the cross-section
 * edges and outside the bend region.  Meshes: straight, lbs, bend.  Labels:
 * pose, angle, max_rel_change (measured against straight), bound (the bound
 * above; empty for straight and lbs). */
int elsa_synth_arm(elsa_context *ctx, const elsa_synth_shape_options *opts,
                   elsa_synth_set **out);

/* The bound on the relative edge-length change of the arm's arc bend
 * (see elsa_synth_arm) for a set made by it; -1 for another kind. */
double elsa_synth_arm_bound(const elsa_synth_set *s);

/* Bend: the geodesic sphere of frequency k (each icosahedron edge in k
 * parts, V = 10 k^2 + 2: 2562, 10242, 16002, 57762 for the paper's sizes
 * 2.5k, 10k, 16k, 58k; k nearest to opts->vertices) scaled to the ellipsoid
 * with semi-axes 2.5, 1, 0.8, then bent along x by arc bends of angles
 * 0 .. opts->angle in opts->steps poses.  opts->open removes the faces with
 * a vertex beyond x = 2 (0.8 of the semi-axis), leaving one boundary loop.
 * Names bend000, bend001, ...; labels: angle, open. */
int elsa_synth_bend(elsa_context *ctx, const elsa_synth_shape_options *opts,
                    elsa_synth_set **out);

/* The embedding benchmarks' smooth non-isometric deformation of a pose, in
 * place on X (V x 3): x += 0.08 sin(1.3 y + 0.7 z), y += 0.08 sin(0.9 x +
 * 1.1 z), z += 0.08 sin(1.2 x + 0.5 y), each from the undeformed
 * coordinates.  On a bent pose it makes a midpoint a real compromise. */
void elsa_synth_bend_deform(int32_t V, double *X);

/* Torus-barrel: a torus (R = 1, r = 0.4, nu x nv quads, nu ~ 2.5 nv, V = nu nv
 * near opts->vertices) with one diagonal per quad drawn at random (seeded),
 * and the same mesh with z scaled by opts->stretch (a tall barrel).  Names
 * torus, barrel; labels: shape, stretch.  Genus 1, closed. */
int elsa_synth_torus_barrel(elsa_context *ctx, const elsa_synth_shape_options *opts,
                            elsa_synth_set **out);

/* Icosahedron: the regular icosahedron (circumradius 1, vertex 0 at the top
 * pole) and the same with vertex 0 reflected through the plane of its five
 * neighbours (pushed in): identical edge lengths, two embeddings.  Names
 * regular, pushed; labels: shape, volume. */
int elsa_synth_icosahedron(elsa_context *ctx, elsa_synth_set **out);

#ifdef __cplusplus
}
#endif
#endif
