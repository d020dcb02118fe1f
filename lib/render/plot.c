/* elsa render: plots drawn by gnuplot from CSV files (see plot.h). */
#include "render/plot.h"
#include "core/file.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

typedef enum plot_kind { PLOT_SCATTER, PLOT_LINES, PLOT_BARS, PLOT_HEATMAP } plot_kind;

elsa_plot_options elsa_plot_options_default(void)
{
    elsa_plot_options o;
    memset(&o, 0, sizeof o);
    o.width = 800;
    o.height = 600;
    o.points = 1;
    return o;
}

/* ---- the CSV table ------------------------------------------------------- */

typedef struct table {
    char *text;         /* the file, cut into fields in place */
    char ***rows;       /* rows[r][c]; row 0 the header */
    int32_t *ncols;     /* fields in each row */
    int32_t *line;      /* the 1-based line of the file each row is on */
    int32_t nrows;
} table;

static void table_free(table *t)
{
    if (t->rows)
        for (int32_t r = 0; r < t->nrows; r++)
            elsa_free(t->rows[r]);
    elsa_free(t->rows);
    elsa_free(t->ncols);
    elsa_free(t->line);
    elsa_free(t->text);
    memset(t, 0, sizeof *t);
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    if (n >= 2 && s[0] == '"' && s[n - 1] == '"') {
        s[n - 1] = '\0';
        s++;
    }
    return s;
}

static int table_read(elsa_context *ctx, const char *path, table *t)
{
    memset(t, 0, sizeof *t);
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, len = 0;
    char *text = elsa_malloc(ctx, cap, 1);
    while (text) {
        size_t got = fread(text + len, 1, cap - len - 1, fp);
        len += got;
        if (len < cap - 1)
            break;
        char *bigger = elsa_realloc(ctx, text, cap * 2, 1);
        if (!bigger) {
            elsa_free(text);
            text = NULL;
            break;
        }
        text = bigger;
        cap *= 2;
    }
    int err = ferror(fp);
    fclose(fp);
    if (!text)
        return ELSA_ENOMEM;
    if (err) {
        elsa_free(text);
        return elsa_error(ctx, ELSA_EIO, "%s: read error", path);
    }
    text[len] = '\0';
    t->text = text;
    int32_t lines = 1;
    for (size_t i = 0; i < len; i++)
        lines += text[i] == '\n';
    t->rows = elsa_malloc(ctx, (size_t)lines, sizeof *t->rows);
    t->ncols = elsa_malloc(ctx, (size_t)lines, sizeof *t->ncols);
    t->line = elsa_malloc(ctx, (size_t)lines, sizeof *t->line);
    if (!t->rows || !t->ncols || !t->line) {
        table_free(t);
        return ELSA_ENOMEM;
    }
    char *line = text;
    int32_t lineno = 0;
    while (line && *line) {
        lineno++;
        char *next = strchr(line, '\n');
        if (next)
            *next++ = '\0';
        char *probe = trim(line);
        if (*probe && *probe != '#') {
            int32_t n = 1;
            for (char *p = line; *p; p++)
                n += *p == ',';
            char **fields = elsa_malloc(ctx, (size_t)n, sizeof *fields);
            if (!fields) {
                table_free(t);
                return ELSA_ENOMEM;
            }
            char *p = line;
            for (int32_t c = 0; c < n; c++) {
                char *comma = strchr(p, ',');
                if (comma)
                    *comma = '\0';
                fields[c] = trim(p);
                p = comma ? comma + 1 : p + strlen(p);
            }
            t->rows[t->nrows] = fields;
            t->line[t->nrows] = lineno;
            t->ncols[t->nrows++] = n;
        }
        line = next;
    }
    if (t->nrows < 1) {
        table_free(t);
        return elsa_error(ctx, ELSA_EINPUT, "%s: empty (no header row)", path);
    }
    return ELSA_OK;
}

static int is_number(const char *s)
{
    char *end;
    if (!*s)
        return 0;
    double v = strtod(s, &end);
    (void)v;
    return *end == '\0';
}

/* ---- checking the data ---------------------------------------------------- */

/* Every row after r0 has as many fields as row r0 (what: "the header", or
 * a heat map's first matrix row); named: row 0 is a header naming columns. */
static int check_fields(elsa_context *ctx, const char *csv, const table *t, int32_t r0,
                        const char *what, int named)
{
    for (int32_t r = r0 + 1; r < t->nrows; r++) {
        int32_t n = t->ncols[r], want = t->ncols[r0];
        if (n == want)
            continue;
        /* the first column missing or extra, named when there is a header */
        int32_t c = n < want ? n : want;
        char col[300];
        if (n < want && named)
            snprintf(col, sizeof col, "column %d (%s)", c + 1, t->rows[0][c]);
        else
            snprintf(col, sizeof col, "column %d", c + 1);
        return elsa_error(ctx, ELSA_EINPUT, "%s: line %d, %s: %s (%d field%s, but line %d, %s, "
                          "has %d)", csv, t->line[r], col, n < want ? "missing" : "extra", n,
                          n == 1 ? "" : "s", t->line[r0], what, want);
    }
    return ELSA_OK;
}

/* Field (r, c) is a value gnuplot can plot: a finite number, or NaN (any
 * spelling strtod takes: a missing value, left out).  Empty fields, words,
 * inf and numbers that overflow are refused. */
static int check_value(elsa_context *ctx, const char *csv, const table *t, int32_t r, int32_t c,
                       int named)
{
    const char *s = t->rows[r][c];
    char where[300];
    if (named)
        snprintf(where, sizeof where, "line %d, column %d (%s)", t->line[r], c + 1,
                 t->rows[0][c]);
    else
        snprintf(where, sizeof where, "line %d, column %d", t->line[r], c + 1);
    if (!*s)
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: empty, not a number (write NaN for a "
                          "missing value)", csv, where);
    char *end;
    double v = strtod(s, &end);
    if (*end != '\0')
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: '%s' is not a number", csv, where, s);
    if (isinf(v))
        return elsa_error(ctx, ELSA_EINPUT, "%s: %s: '%s' is not finite", csv, where, s);
    return ELSA_OK;
}

/* The data rows of column c (under the header) hold values (check_value). */
static int check_column(elsa_context *ctx, const char *csv, const table *t, int32_t c)
{
    for (int32_t r = 1; r < t->nrows; r++) {
        int rc = check_value(ctx, csv, t, r, c, 1);
        if (rc)
            return rc;
    }
    return ELSA_OK;
}

/* The 0-based column named name (or a 1-based number), else -1. */
static int32_t column_of(const table *t, const char *name)
{
    for (int32_t c = 0; c < t->ncols[0]; c++)
        if (!strcmp(t->rows[0][c], name))
            return c;
    char *end;
    long k = strtol(name, &end, 10);
    if (*name && *end == '\0' && k >= 1 && k <= t->ncols[0])
        return (int32_t)k - 1;
    return -1;
}

static int column_error(elsa_context *ctx, const char *csv, const table *t, const char *opt,
                        const char *name)
{
    char list[512] = "";
    size_t used = 0;
    for (int32_t c = 0; c < t->ncols[0] && used < sizeof list - 8; c++)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", c ? ", " : "",
                                 t->rows[0][c]);
    if (used >= sizeof list)
        strcpy(list + sizeof list - 5, "...");
    return elsa_error(ctx, ELSA_EUSAGE, "%s: %s column '%s' is not in the file (columns: %s)",
                      csv, opt, name, list);
}

/* ---- paths and the gnuplot script ------------------------------------------ */

/* How the script (in folder sdir, absolute) should name path: its base name
 * when it lies in sdir, else its absolute path.  0, or -1 when the folder of
 * path does not exist. */
static int name_from(const char *sdir, const char *path, char *out, size_t size)
{
    char d[PATH_MAX], real[PATH_MAX], base[PATH_MAX];
    elsa_file_split(path, d, sizeof d, base, sizeof base);
    if (!realpath(d, real))
        return -1;
    int n;
    if (!strcmp(real, sdir))
        n = snprintf(out, size, "%s", base);
    else
        n = snprintf(out, size, "%s/%s", strcmp(real, "/") ? real : "", base);
    if (n < 0 || (size_t)n >= size) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return 0;
}

/* Writes s as a gnuplot single-quoted string ('' stands for '). */
static void gp_string(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'')
            fputc('\'', f);
        if (*s != '\n')
            fputc(*s, f);
    }
    fputc('\'', f);
}

static const char *const tab10[10] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

static void gp_preamble(FILE *f, const char *kind, const char *data, const char *out,
                        const elsa_plot_options *o)
{
    fprintf(f, "# elsa plot %s (elsa %s).  Re-run in this folder: gnuplot %s\n", kind,
            elsa_version(), "<this file>");
    fprintf(f, "# Set 'data' or 'out' first to reuse it: gnuplot -e \"out='other.png'\" ...\n");
    fprintf(f, "if (!exists(\"data\")) data = ");
    gp_string(f, data);
    fprintf(f, "\nif (!exists(\"out\")) out = ");
    gp_string(f, out);
    fprintf(f, "\nif (strstrt(GPVAL_TERMINALS, \"pngcairo\") > 0) {\n"
               "    set terminal pngcairo size %d,%d noenhanced font 'DejaVu Sans,11' "
               "linewidth 1.5\n"
               "} else {\n"
               "    set terminal png size %d,%d noenhanced\n"
               "}\n"
               "set output out\n"
               "set datafile separator ','\n"
               "set datafile missing 'NaN'\n"
               "set border 3 lc rgb '#404040'\n"
               "set tics nomirror out\n"
               "set grid lc rgb '#e0e0e0' lt 1\n"
               "set key noenhanced top right opaque box lt 1 lc rgb '#c0c0c0'\n",
            o->width, o->height, o->width, o->height);
    for (int i = 0; i < 10; i++)
        fprintf(f, "set style line %d lc rgb '%s' lw 1.5 pt 7 ps 1.1\n", i + 1, tab10[i]);
    if (o->title) {
        fprintf(f, "set title ");
        gp_string(f, o->title);
        fprintf(f, " font ',13'\n");
    }
}

static void gp_label(FILE *f, const char *axis, const char *text)
{
    if (!text)
        return;
    fprintf(f, "set %slabel ", axis);
    gp_string(f, text);
    fputc('\n', f);
}

static const char *const viridis_palette =
    "set palette defined (0 '#440154', 1 '#472D7B', 2 '#3B528B', 3 '#2C728E', 4 '#21918C', "
    "5 '#28AE80', 6 '#5DC863', 7 '#AADC32', 8 '#FDE725')\n";

/* Distinct values of column c in row order of first appearance (pointers into
 * the table); returns the count, at most max (then max + 1 means "more"). */
static int32_t distinct(const table *t, int32_t c, const char **vals, int32_t max)
{
    int32_t n = 0;
    for (int32_t r = 1; r < t->nrows; r++) {
        const char *v = c < t->ncols[r] ? t->rows[r][c] : "";
        int32_t k = 0;
        while (k < n && strcmp(vals[k], v))
            k++;
        if (k == n) {
            if (n == max)
                return max + 1;
            vals[n++] = v;
        }
    }
    return n;
}

enum { MAX_Y = 16, MAX_GROUPS = 24 };

typedef struct plot_spec {
    int32_t x;              /* column or -1 */
    int32_t y[MAX_Y];
    int32_t ny;
    int32_t color_by;       /* column or -1 */
    int heat_colhead, heat_rowhead, heat_labels;
    int32_t heat_r0, heat_first;     /* the first matrix row and column */
    int32_t heat_rows, heat_cols;
    int32_t *heat_order;             /* matrix rows (and columns) in drawing order */
    const char **heat_group;         /* grouped: each matrix row's value, else NULL */
} plot_spec;

static void spec_free(plot_spec *sp)
{
    elsa_free(sp->heat_order);
    elsa_free(sp->heat_group);
    sp->heat_order = NULL;
    sp->heat_group = NULL;
}

/* The name of matrix row i (its first field, or its column header). */
static const char *heat_name(const table *t, const plot_spec *sp, int32_t i)
{
    if (sp->heat_rowhead)
        return t->rows[sp->heat_r0 + i][0];
    return sp->heat_colhead ? t->rows[0][sp->heat_first + i] : "";
}

/* Drawing order of the matrix rows: as in the file, or grouped by the
 * options' labels (sorted by value, stable). */
static int heat_order(elsa_context *ctx, const char *csv, const table *t, plot_spec *sp,
                      const elsa_plot_options *o)
{
    const int32_t n = sp->heat_rows;
    sp->heat_order = elsa_malloc(ctx, (size_t)n, sizeof *sp->heat_order);
    if (!sp->heat_order)
        return ELSA_ENOMEM;
    for (int32_t i = 0; i < n; i++)
        sp->heat_order[i] = i;
    if (o->n_groups <= 0)
        return ELSA_OK;
    if (!o->group_names || !o->group_values)
        return elsa_error(ctx, ELSA_EUSAGE, "heat map groups: NULL names or values");
    if (!sp->heat_rowhead && !sp->heat_colhead)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: grouping needs named rows (a header row or a "
                          "first column of names)", csv);
    if (sp->heat_rows != sp->heat_cols)
        return elsa_error(ctx, ELSA_EUSAGE, "%s: grouping needs a square matrix (this one is "
                          "%d x %d)", csv, sp->heat_rows, sp->heat_cols);
    sp->heat_group = elsa_malloc(ctx, (size_t)n, sizeof *sp->heat_group);
    if (!sp->heat_group)
        return ELSA_ENOMEM;
    for (int32_t i = 0; i < n; i++) {
        const char *name = heat_name(t, sp, i);
        int32_t k = 0;
        while (k < o->n_groups && strcmp(o->group_names[k], name))
            k++;
        if (k == o->n_groups)
            return elsa_error(ctx, ELSA_EINPUT, "%s: row '%s' (line %d) has no %s label", csv,
                              name, t->line[sp->heat_r0 + i],
                              o->group_title ? o->group_title : "group");
        sp->heat_group[i] = o->group_values[k];
    }
    /* insertion sort by value: stable, n is a few thousand at most */
    for (int32_t i = 1; i < n; i++) {
        int32_t v = sp->heat_order[i], j = i;
        while (j > 0 && strcmp(sp->heat_group[sp->heat_order[j - 1]], sp->heat_group[v]) > 0) {
            sp->heat_order[j] = sp->heat_order[j - 1];
            j--;
        }
        sp->heat_order[j] = v;
    }
    return ELSA_OK;
}

static int resolve(elsa_context *ctx, plot_kind kind, const char *csv, const table *t,
                   const elsa_plot_options *o, plot_spec *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->x = sp->color_by = -1;
    if (kind == PLOT_HEATMAP) {
        /* header row / row names when non-numeric; the rest must be numbers */
        int32_t first = t->nrows > 1 ? (is_number(t->rows[1][0]) ? 0 : 1) : 0;
        sp->heat_rowhead = first;
        int colhead = 0;
        for (int32_t c = first; c < t->ncols[0]; c++)
            colhead |= !is_number(t->rows[0][c]);
        sp->heat_colhead = colhead;
        int32_t r0 = colhead ? 1 : 0;
        if (t->nrows - r0 < 1 || t->ncols[r0] - first < 1)
            return elsa_error(ctx, ELSA_EINPUT, "%s: no matrix rows", csv);
        int32_t width = t->ncols[r0] - first;
        int rc = check_fields(ctx, csv, t, r0,
                              colhead ? "the first row under the header" : "the first row", 0);
        for (int32_t r = r0; r < t->nrows && !rc; r++)
            for (int32_t c = first; c < t->ncols[r] && !rc; c++)
                rc = check_value(ctx, csv, t, r, c, 0);
        if (rc)
            return rc;
        sp->heat_labels = colhead || first;
        sp->heat_r0 = r0;
        sp->heat_first = first;
        sp->heat_rows = t->nrows - r0;
        sp->heat_cols = width;
        return heat_order(ctx, csv, t, sp, o);
    }
    if (t->nrows < 2)
        return elsa_error(ctx, ELSA_EINPUT, "%s: no data rows under the header", csv);
    int rc = check_fields(ctx, csv, t, 0, "the header", 1);
    if (rc)
        return rc;
    if (kind != PLOT_BARS && !o->x)
        return elsa_error(ctx, ELSA_EUSAGE, "%s plot needs an x column (--x)",
                          kind == PLOT_SCATTER ? "a scatter" : "a lines");
    if (!o->y || !*o->y)
        return elsa_error(ctx, ELSA_EUSAGE, "the plot needs y columns (--y)");
    if (o->x && (sp->x = column_of(t, o->x)) < 0)
        return column_error(ctx, csv, t, "x", o->x);
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", o->y);
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        if (sp->ny == MAX_Y)
            return elsa_error(ctx, ELSA_EUSAGE, "more than %d y columns", MAX_Y);
        if ((sp->y[sp->ny] = column_of(t, tok)) < 0)
            return column_error(ctx, csv, t, "y", tok);
        sp->ny++;
    }
    if (sp->ny < 1)
        return elsa_error(ctx, ELSA_EUSAGE, "the plot needs y columns (--y)");
    if (kind == PLOT_SCATTER && sp->ny != 1)
        return elsa_error(ctx, ELSA_EUSAGE, "a scatter plot takes one y column, not %d", sp->ny);
    if (o->color_by) {
        if (kind != PLOT_SCATTER)
            return elsa_error(ctx, ELSA_EUSAGE, "colour by a column only in scatter plots");
        if ((sp->color_by = column_of(t, o->color_by)) < 0)
            return column_error(ctx, csv, t, "colour-by", o->color_by);
    }
    /* the columns gnuplot reads as numbers: x (not the labels of bars), y */
    if (kind != PLOT_BARS && (rc = check_column(ctx, csv, t, sp->x)))
        return rc;
    for (int32_t k = 0; k < sp->ny; k++)
        if ((rc = check_column(ctx, csv, t, sp->y[k])))
            return rc;
    return ELSA_OK;
}

/* Labels of a heat map axis keep about this many pixels apart. */
#define HEAT_LABEL_PX 16

/* The tics of a heat map: every step-th name, or one per block of rows
 * sharing a group (every step-th block), as a gnuplot tic list. */
static void heat_tics(FILE *f, const table *t, const plot_spec *sp, const char *axis, int rotate,
                      int32_t step)
{
    const int32_t n = sp->heat_rows;
    fprintf(f, "set %stics%s (", axis, rotate ? " rotate by -60" : "");
    int32_t shown = 0;
    if (!sp->heat_group) {
        for (int32_t i = 0; i < n; i += step) {
            fprintf(f, "%s", shown++ ? ", \\\n    " : "");
            gp_string(f, heat_name(t, sp, sp->heat_order[i]));
            fprintf(f, " %d", i);
        }
    } else {
        int32_t block = 0;
        for (int32_t a = 0; a < n; block++) {
            int32_t b = a + 1;
            const char *v = sp->heat_group[sp->heat_order[a]];
            while (b < n && !strcmp(sp->heat_group[sp->heat_order[b]], v))
                b++;
            if (block % step == 0) {
                fprintf(f, "%s", shown++ ? ", \\\n    " : "");
                gp_string(f, v);
                fprintf(f, " %.1f", 0.5 * (a + b - 1));
            }
            a = b;
        }
    }
    fprintf(f, ")\n");
}

/* A heat map: the matrix (in drawing order) as a datablock, thinned tics,
 * separators between groups. */
static void write_heatmap(FILE *f, const table *t, const plot_spec *sp,
                          const elsa_plot_options *o)
{
    const int32_t n = sp->heat_rows, m = sp->heat_cols;
    const int grouped = sp->heat_group != NULL;
    fprintf(f, "%s", viridis_palette);
    fprintf(f, "set size ratio -1\nunset key\nunset grid\nset tics scale 0\nset border 15\n");
    fprintf(f, "set xrange [-0.5:%d.5]\nset yrange [%d.5:-0.5]\n", m - 1, n - 1);
    /* the square's side in pixels, roughly: the picture less margins for
     * the title, the tic labels and the colour box */
    int32_t side = o->width - 260 < o->height - 170 ? o->width - 260 : o->height - 170;
    if (side < 80)
        side = 80;
    int32_t items = n, longest = 0;
    if (grouped) {
        items = 0;
        for (int32_t a = 0; a < n; items++) {
            int32_t b = a + 1;
            const char *v = sp->heat_group[sp->heat_order[a]];
            while (b < n && !strcmp(sp->heat_group[sp->heat_order[b]], v))
                b++;
            int32_t len = (int32_t)strlen(v);
            longest = len > longest ? len : longest;
            a = b;
        }
    } else if (sp->heat_labels) {
        for (int32_t i = 0; i < n; i++) {
            int32_t len = (int32_t)strlen(heat_name(t, sp, i));
            longest = len > longest ? len : longest;
        }
    }
    if (sp->heat_labels) {
        /* a label per HEAT_LABEL_PX: every step-th item */
        const double per_row = (double)side / (n > m ? n : m);
        const double per_item = grouped ? per_row * n / items : per_row;
        int32_t step = (int32_t)ceil(HEAT_LABEL_PX / per_item);
        if (step < 1)
            step = 1;
        /* x labels lie flat when they fit side by side, else they turn */
        const int rotate = 7.0 * longest > 0.9 * per_item * step;
        heat_tics(f, t, sp, "x", rotate, step);
        heat_tics(f, t, sp, "y", 0, step);
        if (step > 1)
            fprintf(f, "# one %s in %d named (labels %d pixels apart)\n",
                    grouped ? "block" : "row", step, HEAT_LABEL_PX);
    } else {
        fprintf(f, "set xtics auto\nset ytics auto\n");
        if (m > 9)
            fprintf(f, "set xtics rotate by -60\n");
    }
    gp_label(f, "x", o->xlabel ? o->xlabel : grouped ? o->group_title : NULL);
    gp_label(f, "y", o->ylabel ? o->ylabel : grouped ? o->group_title : NULL);
    if (grouped) { /* white lines between the blocks */
        int32_t arrows = 0;
        for (int32_t i = 1; i < n; i++)
            if (strcmp(sp->heat_group[sp->heat_order[i]], sp->heat_group[sp->heat_order[i - 1]])) {
                fprintf(f, "set arrow %d from %.1f,-0.5 to %.1f,%d.5 nohead front lc rgb 'white' "
                        "lw 1.5\n", ++arrows, i - 0.5, i - 0.5, n - 1);
                fprintf(f, "set arrow %d from -0.5,%.1f to %d.5,%.1f nohead front lc rgb 'white' "
                        "lw 1.5\n", ++arrows, i - 0.5, m - 1, i - 0.5);
            }
    }
    fprintf(f, "$matrix << EOD\n");
    int missing = 0;
    for (int32_t i = 0; i < n; i++) {
        const int32_t r = sp->heat_r0 + sp->heat_order[i];
        for (int32_t j = 0; j < m; j++) {
            const int32_t c = sp->heat_first + (grouped ? sp->heat_order[j] : j);
            fprintf(f, "%s%s", j ? " " : "", t->rows[r][c]);
            missing |= isnan(strtod(t->rows[r][c], NULL));
        }
        fputc('\n', f);
    }
    /* one image (no seams between the cells); cell by cell when some are
     * missing, which an image cannot leave out */
    fprintf(f, "EOD\nset datafile separator whitespace\n"
               "plot $matrix matrix using 1:2:3 with image%s notitle\n", missing ? " pixels" : "");
}

static void write_script(FILE *f, plot_kind kind, const table *t, const plot_spec *sp,
                         const elsa_plot_options *o, const char *data, const char *out)
{
    static const char *const names[] = {"scatter", "lines", "bars", "heatmap"};
    gp_preamble(f, names[kind], data, out, o);
    const char *const *hdr = (const char *const *)t->rows[0];
    if (kind == PLOT_HEATMAP) {
        write_heatmap(f, t, sp, o);
        return;
    }
    gp_label(f, "x", o->xlabel ? o->xlabel : sp->x >= 0 ? hdr[sp->x] : NULL);
    gp_label(f, "y", o->ylabel ? o->ylabel : sp->ny == 1 ? hdr[sp->y[0]] : NULL);
    if (o->logy && kind != PLOT_BARS)
        fprintf(f, "set logscale y\n");
    if (kind == PLOT_SCATTER) {
        int32_t x = sp->x + 1, y = sp->y[0] + 1;
        const char *vals[MAX_GROUPS];
        int32_t groups = sp->color_by >= 0 ? distinct(t, sp->color_by, vals, MAX_GROUPS) : 0;
        int numeric = 1;
        for (int32_t r = 1; r < t->nrows && sp->color_by >= 0; r++)
            numeric &= sp->color_by < t->ncols[r] && is_number(t->rows[r][sp->color_by]);
        if (sp->color_by >= 0 && (groups > MAX_GROUPS || (numeric && groups > 10))) {
            fprintf(f, "%s", viridis_palette);
            fprintf(f, "set cblabel ");
            gp_string(f, hdr[sp->color_by]);
            fprintf(f, "\nplot data using (column(%d)):(column(%d)):(column(%d)) skip 1 "
                       "with points pt 7 ps 1.1 lc palette notitle\n",
                    x, y, sp->color_by + 1);
        } else if (sp->color_by >= 0) {
            fprintf(f, "plot \\\n");
            for (int32_t g = 0; g < groups; g++) {
                fprintf(f, "    data using (strcol(%d) eq ", sp->color_by + 1);
                gp_string(f, vals[g]);
                fprintf(f, " ? column(%d) : NaN):(column(%d)) skip 1 with points ls %d "
                           "title ", x, y, g % 10 + 1);
                gp_string(f, vals[g]);
                fprintf(f, "%s\n", g + 1 < groups ? ", \\" : "");
            }
        } else
            fprintf(f, "plot data using (column(%d)):(column(%d)) skip 1 with points ls 1 "
                       "notitle\n", x, y);
        return;
    }
    if (kind == PLOT_LINES) {
        fprintf(f, "plot \\\n");
        for (int32_t k = 0; k < sp->ny; k++) {
            fprintf(f, "    data using (column(%d)):(column(%d)) skip 1 with %s ls %d title ",
                    sp->x + 1, sp->y[k] + 1, o->points ? "linespoints" : "lines", k % 10 + 1);
            gp_string(f, hdr[sp->y[k]]);
            fprintf(f, "%s\n", k + 1 < sp->ny ? ", \\" : "");
        }
        if (sp->ny == 1)
            fprintf(f, "# one curve: its name is the y label\n");
        return;
    }
    /* bars */
    fprintf(f, "set style data histograms\nset style histogram clustered gap 1\n"
               "set style fill solid 0.85 border lc rgb '#303030'\nset boxwidth 0.9\n"
               "set yrange [0:*]\nset offsets 0, 0, graph 0.18, 0\nset grid noxtics ytics\n");
    /* bar labels turn when they would not fit side by side (8 pixels a
     * character, the plot about 100 pixels narrower than the picture) */
    int32_t longest = 0;
    for (int32_t r = 1; r < t->nrows && sp->x >= 0; r++) {
        int32_t len = (int32_t)strlen(t->rows[r][sp->x]);
        longest = len > longest ? len : longest;
    }
    if (t->nrows - 1 > 12 || 8.0 * longest > 0.9 * (o->width - 100) / (t->nrows - 1))
        fprintf(f, "set xtics rotate by -30\n");
    fprintf(f, "set xrange [-0.6:%d.6]\n", t->nrows - 2);
    if (sp->ny == 1)
        fprintf(f, "set key off\n");
    fprintf(f, "plot \\\n");
    for (int32_t k = 0; k < sp->ny; k++) {
        fprintf(f, "    data using (column(%d))", sp->y[k] + 1);
        if (k == 0) {
            if (sp->x >= 0)
                fprintf(f, ":xtic(strcol(%d))", sp->x + 1);
            else
                fprintf(f, ":xtic(sprintf('%%d', $0 + 1))");
        }
        fprintf(f, " skip 1 ls %d title ", k % 10 + 1);
        gp_string(f, hdr[sp->y[k]]);
        fprintf(f, "%s\n", k + 1 < sp->ny ? ", \\" : "");
    }
}

/* ---- running gnuplot --------------------------------------------------------- */

static const char *gnuplot_program(void)
{
    const char *p = getenv("ELSA_GNUPLOT");
    return p && *p ? p : "gnuplot";
}

static int program_found(const char *prog)
{
    if (strchr(prog, '/'))
        return access(prog, X_OK) == 0;
    const char *path = getenv("PATH");
    if (!path || !*path)
        path = "/usr/bin:/bin";
    char buf[PATH_MAX];
    for (const char *p = path; ; ) {
        const char *colon = strchr(p, ':');
        size_t n = colon ? (size_t)(colon - p) : strlen(p);
        snprintf(buf, sizeof buf, "%.*s/%s", (int)n, n ? p : ".", prog);
        if (access(buf, X_OK) == 0)
            return 1;
        if (!colon)
            return 0;
        p = colon + 1;
    }
}

int elsa_plot_available(void)
{
    return program_found(gnuplot_program());
}

/* Runs gnuplot in folder dir on script with out='tmp'.  0, or -1 with the
 * first line gnuplot printed on stderr in msg. */
static int run_gnuplot(const char *dir, const char *script, const char *tmp, char *msg,
                       size_t size)
{
    int pipefd[2];
    msg[0] = '\0';
    if (pipe(pipefd) != 0) {
        snprintf(msg, size, "pipe: %s", strerror(errno));
        return -1;
    }
    char assign[PATH_MAX + 16];
    snprintf(assign, sizeof assign, "out='%s'", tmp);
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(msg, size, "fork: %s", strerror(errno));
        close(pipefd[0]);
        close(pipefd[1]);
        return -1;
    }
    if (pid == 0) {
        int devnull = open("/dev/null", O_RDWR);
        if (devnull >= 0) {
            dup2(devnull, STDIN_FILENO);
            dup2(devnull, STDOUT_FILENO);
        }
        dup2(pipefd[1], STDERR_FILENO);
        close(pipefd[0]);
        if (chdir(dir) != 0)
            _exit(126);
        const char *prog = gnuplot_program();
        execlp(prog, prog, "-e", assign, script, (char *)NULL);
        _exit(127);
    }
    close(pipefd[1]);
    char err[4096];
    size_t len = 0;
    ssize_t got;
    while ((got = read(pipefd[0], err + len, sizeof err - 1 - len)) > 0 ||
           (got < 0 && errno == EINTR))
        if (got > 0)
            len += (size_t)got;
    if (len == sizeof err - 1) { /* drain the rest */
        char sink[1024];
        while (read(pipefd[0], sink, sizeof sink) > 0)
            ;
    }
    close(pipefd[0]);
    err[len] = '\0';
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
        return 0;
    /* the most telling line: the last non-empty line that mentions an error */
    const char *pick = NULL;
    for (char *line = strtok(err, "\n"); line; line = strtok(NULL, "\n")) {
        while (*line == ' ' || *line == '\t' || *line == '^')
            line++;
        if (*line && (!pick || strstr(line, "rror") || strstr(line, "line")))
            pick = line;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127 && !pick)
        snprintf(msg, size, "cannot run %s", gnuplot_program());
    else if (pick)
        snprintf(msg, size, "%s", pick);
    else
        snprintf(msg, size, "gnuplot failed (status %d)", status);
    return -1;
}

static int plot(elsa_context *ctx, plot_kind kind, const char *csv, const char *png,
                const elsa_plot_options *opts)
{
    if (!csv || !png)
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_plot: NULL path");
    elsa_plot_options o = opts ? *opts : elsa_plot_options_default();
    if (o.width < 16 || o.height < 16 || o.width > 16384 || o.height > 16384)
        return elsa_error(ctx, ELSA_EUSAGE, "plot size %dx%d outside 16x16 .. 16384x16384",
                          o.width, o.height);
    /* the script's path; no output may replace the data or the other output */
    char script[PATH_MAX];
    if (o.script)
        snprintf(script, sizeof script, "%s", o.script);
    else {
        size_t n = strlen(png);
        if (n > 4 && !strcasecmp(png + n - 4, ".png"))
            n -= 4;
        snprintf(script, sizeof script, "%.*s.gp", (int)n, png);
    }
    if (elsa_file_same(png, csv))
        return elsa_error(ctx, ELSA_EUSAGE, "%s: the figure would overwrite the data file %s "
                          "(choose another png)", png, csv);
    if (elsa_file_same(script, csv))
        return elsa_error(ctx, ELSA_EUSAGE, "%s: the gnuplot script would overwrite the data "
                          "file %s (choose another script)", script, csv);
    if (elsa_file_same(script, png))
        return elsa_error(ctx, ELSA_EUSAGE, "%s: the gnuplot script and the figure are the same "
                          "file (choose another script)", script);
    table t;
    int rc = table_read(ctx, csv, &t);
    if (rc)
        return rc;
    plot_spec sp;
    rc = resolve(ctx, kind, csv, &t, &o, &sp);
    if (rc) {
        spec_free(&sp);
        table_free(&t);
        return rc;
    }
    if (!elsa_plot_available()) {
        spec_free(&sp);
        table_free(&t);
        return elsa_error(ctx, ELSA_EIO, "%s: gnuplot not found (%s; install gnuplot-nox, or set "
                          "ELSA_GNUPLOT)", png, gnuplot_program());
    }
    /* the script's folder and how it names the data and the picture */
    char sdir_rel[PATH_MAX], sdir[PATH_MAX], data[PATH_MAX], out[PATH_MAX];
    char sbase[PATH_MAX];
    const char *bad = NULL;
    elsa_file_split(script, sdir_rel, sizeof sdir_rel, sbase, sizeof sbase);
    if (!realpath(sdir_rel, sdir))
        bad = o.script ? script : png; /* the default script goes beside the PNG */
    else if (name_from(sdir, png, out, sizeof out))
        bad = png;
    else if (name_from(sdir, csv, data, sizeof data))
        bad = csv;
    if (bad) {
        int e = errno;
        spec_free(&sp);
        table_free(&t);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: its folder: %s", bad, strerror(e));
    }
    /* the script, through a temporary file beside it */
    char stmp[PATH_MAX];
    if ((size_t)snprintf(stmp, sizeof stmp, "%s/.%s.XXXXXX", sdir, sbase) >=
        sizeof stmp) {
        table_free(&t);
        return elsa_error(ctx, ELSA_EIO, "%s: unusable file name", script);
    }
    int sfd = elsa_file_temp(stmp);
    FILE *f = sfd < 0 ? NULL : fdopen(sfd, "w");
    if (!f) {
        int e = errno;
        if (sfd >= 0) {
            close(sfd);
            unlink(stmp);
        }
        spec_free(&sp);
        table_free(&t);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", script, strerror(e));
    }
    write_script(f, kind, &t, &sp, &o, data, out);
    spec_free(&sp);
    table_free(&t);
    int werr = ferror(f) ? (errno ? errno : EIO) : 0;
    if (fclose(f) != 0 && !werr)
        werr = errno;
    if (!werr && rename(stmp, script) != 0)
        werr = errno;
    if (werr) {
        unlink(stmp);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", script, strerror(werr));
    }
    /* gnuplot writes a temporary file beside the PNG, renamed when done */
    char pdir[PATH_MAX], pbase[PATH_MAX], preal[PATH_MAX], tmp[PATH_MAX];
    elsa_file_split(png, pdir, sizeof pdir, pbase, sizeof pbase);
    if (!realpath(pdir, preal))
        return elsa_error(ctx, ELSA_EIO, "%s: cannot write: %s", png, strerror(errno));
    if ((size_t)snprintf(tmp, sizeof tmp, "%s/.%s.XXXXXX", preal, pbase) >= sizeof tmp ||
        strchr(tmp, '\''))
        return elsa_error(ctx, ELSA_EIO, "%s: unusable file name", png);
    int fd = elsa_file_temp(tmp);
    if (fd < 0)
        return elsa_error(ctx, ELSA_EIO, "%s: cannot create a temporary file beside it: %s", png,
                          strerror(errno));
    close(fd);
    char msg[512];
    if (run_gnuplot(sdir, sbase, tmp, msg, sizeof msg)) {
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: gnuplot: %s (script %s)", png, msg, script);
    }
    struct stat st;
    if (stat(tmp, &st) != 0 || st.st_size == 0) {
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: gnuplot wrote nothing (script %s)", png, script);
    }
    if (rename(tmp, png) != 0) {
        int e = errno;
        unlink(tmp);
        return elsa_error(ctx, ELSA_EIO, "%s: cannot rename %s to it: %s", png, tmp, strerror(e));
    }
    return ELSA_OK;
}

int elsa_plot_scatter(elsa_context *ctx, const char *csv, const char *png,
                      const elsa_plot_options *opts)
{
    return plot(ctx, PLOT_SCATTER, csv, png, opts);
}

int elsa_plot_lines(elsa_context *ctx, const char *csv, const char *png,
                    const elsa_plot_options *opts)
{
    return plot(ctx, PLOT_LINES, csv, png, opts);
}

int elsa_plot_bars(elsa_context *ctx, const char *csv, const char *png,
                   const elsa_plot_options *opts)
{
    return plot(ctx, PLOT_BARS, csv, png, opts);
}

int elsa_plot_heatmap(elsa_context *ctx, const char *csv, const char *png,
                      const elsa_plot_options *opts)
{
    return plot(ctx, PLOT_HEATMAP, csv, png, opts);
}
