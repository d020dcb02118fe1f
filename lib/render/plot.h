/* elsa render: plots of tables, drawn by gnuplot.
 *
 * Each function reads the header row of a CSV file (comma-separated, one
 * header row of column names, no quoted commas), checks the columns named in
 * the options, writes a gnuplot script next to the PNG (fig.png -> fig.gp,
 * unless opts->script says otherwise) and runs gnuplot on it.  The script
 * stands on its own: `cd <folder> && gnuplot fig.gp` redraws fig.png, and
 * users may edit it.  It uses the pngcairo terminal (antialiased, DejaVu
 * Sans) when gnuplot has it, else the png terminal.  gnuplot writes to a
 * temporary name that is renamed over the PNG when it succeeds.
 *
 * The program is $ELSA_GNUPLOT if set, else `gnuplot` found in PATH
 * (Debian: gnuplot-nox).
 *
 * Every row must have as many fields as the header (a heat map: as its
 * first matrix row).  The values gnuplot reads as numbers -- x and y of
 * scatter and lines, y of bars, every cell of a heat map but its names --
 * must be finite numbers or NaN (any case: a missing value, left out).  The
 * script is written to a temporary file and renamed.
 *
 * Errors: ELSA_EUSAGE (a column that is not in the file, with the list of
 * those that are; a missing required option; the PNG or the script the same
 * file as the CSV -- same device and inode, so links count -- or as each
 * other, refused before anything is written), ELSA_EINPUT (no header, no data
 * rows, a heat map that is not a numeric matrix, a row with too few or too
 * many fields, a plotted value empty, not a number or infinite: the message
 * names the file, line and column), ELSA_EIO (cannot read the CSV or write
 * the script; gnuplot missing -- "gnuplot not found ... install gnuplot-nox"
 * -- or failing, with its first error line).
 */
#ifndef ELSA_RENDER_PLOT_H
#define ELSA_RENDER_PLOT_H

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct elsa_plot_options {
    const char *x;           /* column of x values (scatter, lines); bars: the
                              * column of bar labels (NULL: 1, 2, 3, ...) */
    const char *y;           /* comma-separated columns (scatter: exactly one;
                              * lines, bars: one curve or bar set each) */
    const char *color_by;    /* scatter: one colour and key entry per distinct
                              * value of this column (NULL: one colour); a
                              * numeric column with more than 10 distinct
                              * values gets a continuous palette instead */
    const char *title;       /* NULL: none */
    const char *xlabel;      /* NULL: the x column's name */
    const char *ylabel;      /* NULL: the y column's name when there is one */
    const char *script;      /* path of the script; NULL: the PNG's with .gp */
    int32_t width, height;   /* pixels (default 800 x 600) */
    int logy;                /* logarithmic y axis (lines, scatter) */
    int points;              /* lines: mark the data points (default 1) */
    /* heat map: group rows and columns by a label, given as n_groups pairs
     * (group_names[i], group_values[i]): a row name and its label value.
     * The matrix must be square with named rows (header or first column);
     * every row name must be listed.  Rows (and columns, alike) are sorted by
     * value (strcmp, stable), separated by white lines, and the tics name
     * the values at the middle of each block.  NULL / 0: no grouping. */
    const char *const *group_names;
    const char *const *group_values;
    int32_t n_groups;
    const char *group_title; /* the label's name, for the axis titles (NULL: none) */
} elsa_plot_options;

/* The defaults: everything NULL/0 except width 800, height 600, points 1. */
ELSA_API elsa_plot_options elsa_plot_options_default(void);

/* PCA scores and the like: one point per row at (x, y). */
ELSA_API int elsa_plot_scatter(elsa_context *ctx, const char *csv, const char *png,
                               const elsa_plot_options *opts);

/* Error curves: one line per y column against x. */
ELSA_API int elsa_plot_lines(elsa_context *ctx, const char *csv, const char *png,
                             const elsa_plot_options *opts);

/* Explained variance: one bar per row (clustered when several y columns),
 * labelled by the x column. */
ELSA_API int elsa_plot_bars(elsa_context *ctx, const char *csv, const char *png,
                            const elsa_plot_options *opts);

/* Distance matrices: a square colour image of a numeric matrix.  The file
 * may have a header row of column names and a first column of row names
 * (detected: non-numeric); names label the axes, thinned to every k-th
 * name so that labels keep about 16 pixels apart (k from the picture's
 * size and the row count), or with groups (options above) the blocks of
 * rows sharing a label.  The script holds the matrix (reordered when
 * grouped) as a datablock, so its tics name the right rows; 'data' is not
 * read by it.  x and y options are ignored.  Errors besides those above:
 * ELSA_EUSAGE grouping a matrix that is not square or has no names,
 * ELSA_EINPUT a row name missing from the groups. */
ELSA_API int elsa_plot_heatmap(elsa_context *ctx, const char *csv, const char *png,
                               const elsa_plot_options *opts);

/* 1 when the gnuplot program can be found (see above), else 0. */
ELSA_API int elsa_plot_available(void);

#ifdef __cplusplus
}
#endif
#endif
