/* figutil: what every analysis program of the paper's experiments shares --
 * the output folder, the shared data folder, file names inside the output
 * folder, meshes made from positions, contact sheets and plots written to
 * PNG, and one-line error exits.  Not part of libelsa: a small static
 * library linked into the programs of analysis/ only.
 *
 * Every program is `prog OUTDIR`: it creates OUTDIR (if missing), writes its
 * figures (PNG), a CSV of the numbers and OUTDIR/<fig>_summary.md.  Real
 * data is looked for in $ELSA_DATA, else in the data folder meson was
 * configured with (FIG_DATA_DIR: ../shared/data beside the source tree);
 * when a set is absent the program falls back to synthetic data and says
 * so on stdout and in its summary. */
#ifndef ELSA_ANALYSIS_FIGUTIL_H
#define ELSA_ANALYSIS_FIGUTIL_H

#include <stdio.h>

#include "elsa.h"
#include "synth.h"

typedef struct fig {
    const char *prog;   /* program name for messages */
    const char *dir;    /* the output folder */
    elsa_context *ctx;
    double t0;          /* start time (elsa_now) */
} fig;

/* Parses `prog OUTDIR`, creates OUTDIR, allocates the context.  Returns 0,
 * or the exit status (1 usage, 4 I/O) after printing why.  -h or --help
 * prints the usage and about (what the program does) and exits 0. */
int fig_init(fig *f, const char *prog, const char *about, int argc, char **argv);

/* Frees the context; returns code. */
int fig_done(fig *f, int code);

/* Prints "prog: what: <context message>" and returns the exit status of the
 * context's status (elsa_exit_code). */
int fig_fail(fig *f, const char *what);

/* buf = OUTDIR/name.  Exits the program (status 4) when it does not fit. */
const char *fig_path(const fig *f, char *buf, size_t size, const char *name);

/* fopen(OUTDIR/name, "w"); NULL after printing why. */
FILE *fig_open(const fig *f, const char *name);

/* buf = <data root>/sub.  Returns 1 when that file or folder exists. */
int fig_data(char *buf, size_t size, const char *sub);

/* The faces of the face experiments, subjects x (neutral, happy, angry):
 * with ict = 1 the ICT face model's subjects composed from <data>/ict-face
 * (as `elsa synth ict`), else synthetic faces of 5,000 vertices.  model
 * (size bytes) receives the ICT folder.  Returns 0 with *set made, -1 when
 * the ICT model is absent (*set NULL), else fig_fail's exit status. */
int fig_faces(fig *f, int ict, int subjects, char *model, size_t size, elsa_synth_set **set);

/* A new mesh with the faces of topology t and positions X (V x 3, copied);
 * NULL when out of memory. */
elsa_mesh *fig_mesh(const elsa_topology *t, const double *X);

/* Renders items with opts into OUTDIR/name (PNG); prints the path.
 * Without rendering built in, prints a note and returns ELSA_OK without a
 * file (*written = 0).  written may be NULL. */
int fig_sheet(fig *f, const char *name, const elsa_render_item *items, int32_t n,
              const elsa_render_options *opts, int *written);

/* An item: mesh m in panel p with palette colour c (no scalar). */
elsa_render_item fig_item(const elsa_mesh *m, int32_t panel, int32_t color);

/* Runs a plot function on OUTDIR/csv -> OUTDIR/png; a missing gnuplot is a
 * note, not an error (*written = 0). */
typedef int (*fig_plot_fn)(elsa_context *, const char *, const char *, const elsa_plot_options *);
int fig_plot(fig *f, fig_plot_fn fn, const char *csv, const char *png,
             const elsa_plot_options *opts, int *written);

/* The warm-start mode of interpolation sequences: FIG_WARM=predict|previous|
 * none|anchored when set, else def (enum elsa_interp_warm).  name (may be
 * NULL) receives a short description. */
int fig_warm(int def, const char **name);

/* Seconds since fig_init. */
double fig_elapsed(const fig *f);

/* Per-vertex displacement |X - Y| (V values) into d; returns the largest. */
double fig_displacement(int32_t V, const double *X, const double *Y, double *d);

/* The bounding-box diagonal of X (V x 3). */
double fig_diagonal(int32_t V, const double *X);

#endif
