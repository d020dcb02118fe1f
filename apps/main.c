/* elsa: the command-line dispatcher, in the manner of git:
 * `elsa <command> [options] [files]`. */
#include <getopt.h>
#include <hdf5.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"info", elsa_cmd_info, "describe mesh files (or a shape-space store)"},
    {"import", elsa_cmd_import, "import meshes of one connectivity into a shape-space store"},
    {"export", elsa_cmd_export, "write a stored mesh, its lengths or a result back out"},
    {"synth", elsa_cmd_synth, "generate synthetic mesh sets with known truth"},
    {"procrustes", elsa_cmd_procrustes, "Procrustes distances and GPA of the stored positions"},
    {"render", elsa_cmd_render, "draw meshes into a PNG: shaded views, colour maps, contact sheets"},
    {"plot", elsa_cmd_plot, "plot a CSV table with gnuplot: scatter, lines, bars, heat map"},
    {"embed", elsa_cmd_embed, "realise edge lengths as a mesh (the embedder)"},
    {"interp", elsa_cmd_interp, "in-betweens and sequences from a few meshes (edge-length interpolation)"},
    {"conformal", elsa_cmd_conformal, "conformal map of a genus-0 mesh to the sphere, as a morph"},
    {"close-holes", elsa_cmd_close_holes, "close the boundary loops of a mesh with fans"},
    {"mean", elsa_cmd_mean, "mean shape of stored rows (lengths, circular-mean angles), embedded"},
    {"pca", elsa_cmd_pca, "principal modes of the stored length vectors (Gram trick)"},
    {"project", elsa_cmd_project, "scores on the PCA modes; compactness, generalisation, specificity"},
    {"walk", elsa_cmd_walk, "shapes along PCA modes, embedded as meshes"},
    {"dist", elsa_cmd_dist, "distance matrix of the stored length vectors"},
    {"expr", elsa_cmd_expr, "mean expression change over paired subjects, realised as a mesh"},
    {"compare", elsa_cmd_compare, "edge-length against Procrustes distances (Spearman, Mantel)"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: elsa [--version] [--help] <command> [options] [files]\n\n"
               "Edge-Length Shape Analysis: statistics of triangle meshes that share one\n"
               "connectivity, in the space of their edge lengths.\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
        fprintf(f, "  %-12s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n'elsa <command> --help' describes a command.  Commands that take more\n"
               "than a second show progress on stderr: a bar on a terminal, a line per step\n"
               "with the elapsed time when given --progress; -q silences it.\n"
               "exit status: 0 ok, 1 usage error, 2 bad input, 3 numerical failure, "
               "4 I/O failure\n");
}

int main(int argc, char **argv)
{
    /* No HDF5 clean-up at exit: after a store's close has failed (a full
     * disk), HDF5 1.10's own atexit pass over the leftover file crashes in
     * H5F__close_cb.  The program has closed, or removed, what it wrote. */
    H5dont_atexit();
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        if (argc > 2 && strcmp(argv[1], "help") == 0) {
            char help[] = "--help";
            char *args[] = {argv[2], help, NULL};
            for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
                if (!strcmp(commands[i].name, argv[2]))
                    return commands[i].run(2, args);
        }
        usage(stdout);
        return CLI_OK;
    }
    if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
        printf("elsa %s\n", elsa_version());
        return CLI_OK;
    }
    opterr = 0; /* one message per error, elsa's own (cli_unknown_option) */
    /* --progress, in any command's options (before a "--"): progress lines
     * on stderr when it is not a terminal (cli.h, cli_progress) */
    for (int i = 2; i < argc && strcmp(argv[i], "--"); i++)
        if (!strcmp(argv[i], "--progress")) {
            cli_progress_request(1);
            memmove(argv + i, argv + i + 1, sizeof *argv * (size_t)(argc - i));
            argc--;
            i--;
        }
    for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
        if (!strcmp(commands[i].name, argv[1]))
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "elsa: '%s' is not an elsa command; see 'elsa --help'\n", argv[1]);
    return CLI_USAGE;
}
