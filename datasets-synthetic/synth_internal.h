/* elsa synth internals: the private part of a set and shared builders. */
#ifndef ELSA_SYNTH_INTERNAL_H
#define ELSA_SYNTH_INTERNAL_H

#include "synth.h"

/* Produces mesh i of s into X (V x 3); i already checked. */
typedef int (*synth_positions_fn)(elsa_context *ctx, const elsa_synth_set *s, int32_t i,
                                  double *X);

struct elsa_synth_private {
    synth_positions_fn positions; /* NULL: copy from X_all */
    double *X_all;                /* n x V x 3 when precomputed, else NULL */
    void *state;                  /* kind-specific, freed with free_state */
    void (*free_state)(void *state);
};

/* A new set with n meshes, V vertices, F faces and the given label keys
 * (copied); faces, names and values zeroed/NULL to be filled.  When
 * precompute is nonzero X_all (n x V x 3) is allocated. */
int synth_set_alloc(elsa_context *ctx, const char *kind, int32_t n, int32_t V, int32_t F,
                    int32_t n_keys, const char *const *keys, int precompute,
                    elsa_synth_set **out);

/* Sets name i / label (i, k) to a printf-formatted string. */
int synth_set_name(elsa_context *ctx, elsa_synth_set *s, int32_t i, const char *fmt, ...)
    ELSA_PRINTF(4, 5);
int synth_set_value(elsa_context *ctx, elsa_synth_set *s, int32_t i, int32_t k, const char *fmt,
                    ...) ELSA_PRINTF(5, 6);

/* Tube of nr rings of nt vertices between two poles: vertex 0 is the pole
 * before ring 0, ring j vertex k is 1 + j nt + k, the last vertex the pole
 * after ring nr-1.  With ring j at axial position increasing along +axis
 * and k counter-clockwise seen from +axis, the faces (2 nt nr of them) have
 * outward normals.  faces holds 2 nt nr x 3. */
void synth_tube_faces(int32_t nr, int32_t nt, int32_t *faces);

/* The regular icosahedron with circumradius 1, vertex 0 at (0, 0, 1), its
 * neighbours 1..5 on the plane z = 1/sqrt(5), outward faces. */
void synth_icosahedron_base(double X[36], int32_t T[60]);

/* Geodesic sphere of frequency k >= 1: V = 10 k^2 + 2, F = 20 k^2, on the
 * unit sphere, outward.  X (V x 3) and T (F x 3) allocated with elsa_malloc. */
int synth_geodesic_sphere(elsa_context *ctx, int32_t k, double **X, int32_t **T);

/* Arc bend along x: points with x < x0 stay, x in [x0, x0 + len] go onto a
 * circular arc of radius len / angle bending towards +y (cross-sections
 * rigid), points beyond follow rigidly.  angle in radians; 0 is identity. */
void synth_arc_bend(double x0, double len, double angle, const double *p, double *q);

/* Maximal relative edge-length change |l'/l - 1| between two embeddings. */
double synth_max_rel_change(int32_t F, const int32_t *faces, const double *A, const double *B);

/* The ICT face model (ict_model.c): a folder of ICT-FaceKit OBJs or elsa's
 * packed HDF5 copy (synth.h, elsa_synth_ict_pack).  open reads the neutral
 * mesh (triangulated as fans) and counts the identity modes (ELSA_EUSAGE
 * when fewer than want, checked first); shape gives
 * the positions (V x 3) of "identityNNN" or an expression ("mouthSmile_L"),
 * identical from either source.  Errors name the file and what is wrong:
 * ELSA_EIO a missing path or file, ELSA_EINPUT a damaged or foreign file, a
 * mesh of other connectivity, ELSA_EUSAGE an identity beyond the model's. */
typedef struct ict_model ict_model;
int ict_model_open(elsa_context *ctx, const char *path, int32_t want, ict_model **out);
const elsa_mesh *ict_model_neutral(const ict_model *m);
int32_t ict_model_identities(const ict_model *m);
int ict_model_shape(elsa_context *ctx, ict_model *m, const char *name, double *X);
void ict_model_close(ict_model **m);

/* Checks the ranges documented in synth.h; ELSA_EUSAGE naming the option. */
int synth_check_shape_options(elsa_context *ctx, const elsa_synth_shape_options *o);

#endif
