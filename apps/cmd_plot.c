/* elsa plot: figures of CSV tables, drawn by gnuplot. */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *plot_help =
    "usage: elsa plot KIND DATA.csv -o FIG.png [options]\n\n"
    "Plots a CSV table (header row of column names, comma-separated) with\n"
    "gnuplot (Debian: gnuplot-nox).  The gnuplot script is kept beside the\n"
    "figure (FIG.gp): 'cd <folder> && gnuplot FIG.gp' redraws it, and it may be\n"
    "edited.  Columns are named as in the header, or numbered from 1.\n\n"
    "kinds:\n"
    "  scatter   points (x, y), e.g. PCA scores; --color-by a label column gives one\n"
    "            colour and key entry per value (a numeric column with many values:\n"
    "            a colour scale)\n"
    "  lines     curves y1, y2, ... against x, e.g. errors along a sequence\n"
    "  bars      one bar per row (clustered for several y), e.g. explained\n"
    "            variance per mode; --x names the bar labels\n"
    "  heatmap   a numeric matrix as an image, e.g. a distance matrix; a header\n"
    "            row and a first column of names are recognised and label the axes\n"
    "            (every k-th name when they would overlap); --by LABEL --labels FILE\n"
    "            sorts the rows and columns by a label and draws its blocks\n\n"
    "options:\n"
    "  -o, --output FILE    the PNG to write\n"
    "      --x COL          the x column (scatter, lines) or bar labels (bars)\n"
    "      --y COLS         comma-separated y columns (scatter: one)\n"
    "      --color-by COL   scatter: colour the points by this column\n"
    "      --title TEXT     a title over the plot\n"
    "      --xlabel TEXT    the x axis label (default: the x column's name)\n"
    "      --ylabel TEXT    the y axis label (default: the y column's name)\n"
    "      --size WxH       pixels (default 800x600)\n"
    "      --logy           logarithmic y axis (scatter, lines)\n"
    "      --no-points      lines: no point markers\n"
    "      --script FILE    where to write the gnuplot script (default FIG.gp)\n"
    "      --by LABEL       heatmap: group the rows and columns by this label:\n"
    "                       sorted by its value, white lines between the blocks,\n"
    "                       one tic per block\n"
    "      --labels FILE    where the rows' labels are: a labels CSV (name,<key>,...\n"
    "                       as for 'elsa import --labels') or a store (.h5)\n"
    "  -q, --quiet          print nothing on success\n"
    "  -h, --help           this text\n\n"
    "Every row must have as many fields as the header.  The values plotted (x and\n"
    "y of scatter and lines, y of bars, a heat map's cells but its names) must be\n"
    "finite numbers or NaN (a missing value, left out).\n\n"
    "exit status: 0 ok, 1 usage (unknown kind or column, bad option, -o or --script\n"
    "the same file as the CSV or as each other, --by on a matrix that is not\n"
    "square or has no names), 2 bad input (no data rows, a row with too few or too\n"
    "many fields, a plotted value empty, not a number or infinite, a labels file\n"
    "without the label or without a row of the matrix), 4 I/O failure (cannot read\n"
    "or write, gnuplot missing or failing).\n";

enum { OPT_X = 256, OPT_Y, OPT_COLOR_BY, OPT_TITLE, OPT_XLABEL, OPT_YLABEL, OPT_SIZE,
       OPT_LOGY, OPT_NOPOINTS, OPT_SCRIPT, OPT_BY, OPT_LABELS };

/* The rows' values of label key from a labels CSV or a store, as (name,
 * value) pairs into g (names[i], values[i], n); freed by groups_free. */
typedef struct groups {
    int64_t n;
    char **names, **values;
    elsa_store_label_table *table;
} groups;

static void groups_free(groups *g)
{
    if (!g->table && g->names)
        for (int64_t i = 0; i < g->n; i++) {
            free(g->names[i]);
            free(g->values[i]);
        }
    if (g->table || g->names) {
        free(g->names);
        free(g->values);
    }
    elsa_store_label_table_free(&g->table);
    memset(g, 0, sizeof *g);
}

static int groups_read(elsa_context *ctx, const char *path, const char *key, groups *g)
{
    memset(g, 0, sizeof *g);
    if (cli_is_store(path)) {
        elsa_store *s = NULL;
        int rc = elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s);
        if (rc)
            return rc;
        g->n = elsa_store_N(s);
        g->names = calloc((size_t)g->n + 1, sizeof *g->names);
        g->values = calloc((size_t)g->n + 1, sizeof *g->values);
        rc = g->names && g->values ? ELSA_OK : elsa_error(ctx, ELSA_ENOMEM, "out of memory");
        for (int64_t i = 0; i < g->n && !rc; i++) {
            g->names[i] = malloc(ELSA_STORE_STRING_MAX);
            g->values[i] = malloc(ELSA_STORE_STRING_MAX);
            if (!g->names[i] || !g->values[i])
                rc = elsa_error(ctx, ELSA_ENOMEM, "out of memory");
            if (!rc)
                rc = elsa_store_row_name(ctx, s, i, g->names[i], ELSA_STORE_STRING_MAX);
            if (!rc)
                rc = elsa_store_label_get(ctx, s, key, i, g->values[i], ELSA_STORE_STRING_MAX);
        }
        if (rc == ELSA_EINPUT)
            elsa_error_prefix(ctx, "%s: ", path);
        elsa_store_close(&s);
        return rc;
    }
    int rc = elsa_store_label_table_read(ctx, path, &g->table);
    if (rc)
        return rc;
    int32_t k = 0;
    while (k < g->table->n_keys && strcmp(g->table->keys[k], key))
        k++;
    if (k == g->table->n_keys)
        return elsa_error(ctx, ELSA_EINPUT, "%s: no column '%s' (the header names %d label%s)",
                          path, key, g->table->n_keys, g->table->n_keys == 1 ? "" : "s");
    g->n = g->table->n_rows;
    g->names = calloc((size_t)g->n + 1, sizeof *g->names);
    g->values = calloc((size_t)g->n + 1, sizeof *g->values);
    if (!g->names || !g->values)
        return elsa_error(ctx, ELSA_ENOMEM, "out of memory");
    for (int64_t i = 0; i < g->n; i++) {
        g->names[i] = g->table->names[i];
        g->values[i] = g->table->values[i * g->table->n_keys + k];
    }
    return ELSA_OK;
}

/* A plot kind's library function. */
typedef int (*plot_fn)(elsa_context *, const char *, const char *, const elsa_plot_options *);

typedef struct plot_args {
    elsa_plot_options o;
    plot_fn fn;
    const char *csv, *output, *by, *labels;
    int quiet, help;
} plot_args;

static plot_fn plot_kind(const char *kind)
{
    return !strcmp(kind, "scatter")   ? elsa_plot_scatter
           : !strcmp(kind, "lines")   ? elsa_plot_lines
           : !strcmp(kind, "bars")    ? elsa_plot_bars
           : !strcmp(kind, "heatmap") ? elsa_plot_heatmap
                                      : NULL;
}

/* The option of getopt code c, with its value arg, into a. */
static int parse_option(plot_args *a, int c, const char *arg)
{
    switch (c) {
    case 'o': a->output = arg; break;
    case OPT_X: a->o.x = arg; break;
    case OPT_Y: a->o.y = arg; break;
    case OPT_COLOR_BY: a->o.color_by = arg; break;
    case OPT_TITLE: a->o.title = arg; break;
    case OPT_XLABEL: a->o.xlabel = arg; break;
    case OPT_YLABEL: a->o.ylabel = arg; break;
    case OPT_SIZE: {
        int w, h, used = 0;
        if (sscanf(arg, "%dx%d%n", &w, &h, &used) != 2 || arg[used] || w < 16 || h < 16 ||
            w > 16384 || h > 16384)
            return cli_usage_error("plot", "--size '%s': not WxH (16..16384 each)", arg);
        a->o.width = w;
        a->o.height = h;
        break;
    }
    case OPT_LOGY: a->o.logy = 1; break;
    case OPT_NOPOINTS: a->o.points = 0; break;
    case OPT_SCRIPT: a->o.script = arg; break;
    case OPT_BY: a->by = arg; break;
    case OPT_LABELS: a->labels = arg; break;
    case 'q': a->quiet = 1; break;
    default: return cli_unknown_option("plot");
    }
    return CLI_OK;
}

/* The command line into a: CLI_OK (a->help set for --help, where parsing
 * stops) or the usage error. */
static int parse(int argc, char **argv, plot_args *a)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},  {"x", required_argument, NULL, OPT_X},
        {"y", required_argument, NULL, OPT_Y},
        {"color-by", required_argument, NULL, OPT_COLOR_BY},
        {"colour-by", required_argument, NULL, OPT_COLOR_BY},
        {"title", required_argument, NULL, OPT_TITLE},
        {"xlabel", required_argument, NULL, OPT_XLABEL},
        {"ylabel", required_argument, NULL, OPT_YLABEL},
        {"size", required_argument, NULL, OPT_SIZE}, {"logy", no_argument, NULL, OPT_LOGY},
        {"no-points", no_argument, NULL, OPT_NOPOINTS},
        {"script", required_argument, NULL, OPT_SCRIPT},
        {"by", required_argument, NULL, OPT_BY}, {"labels", required_argument, NULL, OPT_LABELS},
        {"quiet", no_argument, NULL, 'q'},         {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    *a = (plot_args){.o = elsa_plot_options_default()};
    int c, code;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:qh", longopts)) != -1) {
        if (c == 'h') {
            a->help = 1;
            return CLI_OK;
        }
        if ((code = parse_option(a, c, optarg)))
            return code;
    }
    if (argc - optind < 1)
        return cli_usage_error("plot", "no plot kind given (scatter, lines, bars, heatmap)");
    if (!(a->fn = plot_kind(argv[optind])))
        return cli_usage_error("plot", "'%s' is not a plot kind (scatter, lines, bars, heatmap)",
                               argv[optind]);
    if (argc - optind != 2)
        return cli_usage_error("plot", argc - optind < 2 ? "no CSV file given"
                                                         : "more than one CSV file given");
    a->csv = argv[optind + 1];
    if (!a->output)
        return cli_usage_error("plot", "no output file (-o FIG.png)");
    if (!cli_has_extension(a->output, ".png"))
        return cli_usage_error("plot", "output '%s' is not a .png file", a->output);
    if ((a->by || a->labels) && a->fn != elsa_plot_heatmap)
        return cli_usage_error("plot", "--by and --labels group a heatmap");
    if (!a->by != !a->labels)
        return cli_usage_error("plot", "--by LABEL and --labels FILE go together");
    return CLI_OK;
}

/* The CSV and labels against the figure and its script (default FIG.gp). */
static int check_files(const plot_args *a)
{
    char script[4200];
    const size_t n = strlen(a->output);
    if (a->o.script)
        snprintf(script, sizeof script, "%s", a->o.script);
    else
        snprintf(script, sizeof script, "%.*s.gp", (int)(n - 4), a->output);
    const char *in[2] = {a->csv, a->labels}, *outs[2] = {a->output, script};
    return cli_check_outputs("plot", in, a->labels ? 2 : 1, outs, 2);
}

/* Reads the groups (--by, --labels) and draws the figure. */
static int run(plot_args *a)
{
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("plot", CLI_IO, "out of memory");
    int code = CLI_OK;
    groups g = {0};
    if (a->by && groups_read(ctx, a->labels, a->by, &g))
        code = cli_fail("plot", ctx);
    a->o.group_names = (const char *const *)g.names;
    a->o.group_values = (const char *const *)g.values;
    a->o.n_groups = (int32_t)g.n;
    a->o.group_title = a->by;
    if (!code && a->fn(ctx, a->csv, a->output, &a->o))
        code = elsa_context_status(ctx) == ELSA_EUSAGE
                   ? cli_usage_error("plot", "%s", elsa_context_message(ctx))
                   : cli_fail("plot", ctx);
    else if (!code && !a->quiet)
        printf("wrote %s (%s script beside it)\n", a->output,
               a->o.script ? a->o.script : "gnuplot");
    groups_free(&g);
    elsa_context_free(&ctx);
    return code;
}

int elsa_cmd_plot(int argc, char **argv)
{
    plot_args a;
    int code = parse(argc, argv, &a);
    if (code || a.help) {
        if (a.help)
            fputs(plot_help, stdout);
        return code;
    }
    code = check_files(&a);
    return code ? code : run(&a);
}
