/* elsa export: a stored mesh, a row of lengths or bending angles, or a
 * result dataset, back out of a shape-space store. */
#include <errno.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *export_help =
    "usage: elsa export STORE --row NAME|INDEX -o MESH\n"
    "       elsa export STORE --lengths|--bending --row NAME|INDEX [-o FILE]\n"
    "       elsa export STORE --result NAME/DATASET [--row INDEX] [-o FILE]\n\n"
    "Writes one stored shape back out: as a mesh (template faces, stored\n"
    "positions; OBJ, OFF, PLY or STL by the extension of MESH), or its edge\n"
    "lengths or bending angles as text, one number per line in the edge order of\n"
    "/topology/edges (%.17g: exact; bending angles of boundary edges are nan).\n"
    "--result writes a result dataset /results/NAME/DATASET: a vector one value\n"
    "per line, a matrix one row per line with values separated by commas, or\n"
    "with --row only that row, one value per line.\n\n"
    "A row is found by name first; a whole number that is not a name is a row\n"
    "index (0-based).\n\n"
    "In a store repaired on import (--drop-duplicates, --split-pinched; elsa info\n"
    "says so) meshes have the repaired vertices and faces, not the files':\n"
    "/topology/source/vertex and /topology/source/face give each vertex's and\n"
    "face's number in the imported files.\n\n"
    "options:\n"
    "  -r, --row NAME|INDEX   the shape (or result row)\n"
    "      --lengths          write the row's edge lengths\n"
    "      --bending          write the row's bending angles\n"
    "      --result NAME/DATASET  write a result dataset\n"
    "  -o, --output FILE      output file ('-' or none: stdout, text only)\n"
    "  -b, --binary           binary PLY/STL for mesh output\n"
    "  -q, --quiet            no message on success\n"
    "  -h, --help             this text\n\n"
    "exit status: 0 ok, 1 usage, 2 bad input (not a store, no such row or\n"
    "result), 4 I/O failure.\n";

/* The row named or numbered by text, or -1 with a message. */
static int64_t resolve_row(elsa_context *ctx, const elsa_store *s, const char *text)
{
    int64_t row;
    if (elsa_store_row_index(ctx, s, text, &row) == ELSA_OK)
        return row;
    if (elsa_context_status(ctx) != ELSA_EINPUT)
        return -1;
    char *end;
    errno = 0;
    long long v = strtoll(text, &end, 10);
    if (*text && !*end && !errno && v >= 0 && v < elsa_store_N(s)) {
        elsa_context_clear(ctx);
        return (int64_t)v;
    }
    elsa_error(ctx, ELSA_EINPUT, "%s: no row named '%s'%s (N = %lld)", elsa_store_path(s), text,
               *text && !*end ? " and no such index" : "", (long long)elsa_store_N(s));
    return -1;
}

typedef struct export_args {
    const char *store;    /* the one STORE argument */
    const char *row_text; /* --row, or NULL */
    const char *result;   /* --result NAME/DATASET, or NULL */
    const char *out;      /* -o, or NULL (stdout) */
    int lengths, bending, binary, quiet;
    int mesh_out;         /* neither --lengths, --bending nor --result */
    char rname[ELSA_STORE_STRING_MAX], dname[ELSA_STORE_STRING_MAX]; /* --result split */
} export_args;

/* --result NAME/DATASET into a->rname and a->dname. */
static int parse_result_name(export_args *a)
{
    const char *result = a->result, *slash = strchr(result, '/');
    if (!slash || slash == result || !slash[1] || strchr(slash + 1, '/') ||
        (size_t)(slash - result) >= sizeof a->rname || strlen(slash + 1) >= sizeof a->dname)
        return cli_usage_error("export", "--result wants NAME/DATASET, not '%s'", result);
    snprintf(a->rname, sizeof a->rname, "%.*s", (int)(slash - result), result);
    snprintf(a->dname, sizeof a->dname, "%s", slash + 1);
    return CLI_OK;
}

/* The options and their combinations; -1 after --help. */
static int parse(int argc, char **argv, export_args *a)
{
    static const struct option longopts[] = {
        {"row", required_argument, NULL, 'r'},    {"lengths", no_argument, NULL, 'L'},
        {"bending", no_argument, NULL, 'B'},      {"result", required_argument, NULL, 'R'},
        {"output", required_argument, NULL, 'o'}, {"binary", no_argument, NULL, 'b'},
        {"quiet", no_argument, NULL, 'q'},        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    int c;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "r:o:bqh", longopts)) != -1) {
        switch (c) {
        case 'r': a->row_text = optarg; break;
        case 'L': a->lengths = 1; break;
        case 'B': a->bending = 1; break;
        case 'R': a->result = optarg; break;
        case 'o': a->out = optarg; break;
        case 'b': a->binary = 1; break;
        case 'q': a->quiet = 1; break;
        case 'h': fputs(export_help, stdout); return -1;
        default: return cli_unknown_option("export");
        }
    }
    if (argc - optind != 1)
        return cli_usage_error("export", "give exactly one store");
    a->store = argv[optind];
    if (a->lengths + a->bending + (a->result != NULL) > 1)
        return cli_usage_error("export", "choose one of --lengths, --bending, --result");
    if (!a->result && !a->row_text)
        return cli_usage_error("export", "no --row given");
    const char *out = a->out;
    a->mesh_out = !a->lengths && !a->bending && !a->result;
    if (a->mesh_out && (!out || !strcmp(out, "-")))
        return cli_usage_error("export", "a mesh needs an output file (-o MESH.obj)");
    if (a->mesh_out && !elsa_mesh_file_supported(out))
        return cli_usage_error("export", "'%s': unknown mesh extension (.obj .off .ply .stl)",
                               out);
    if (a->binary &&
        !(a->mesh_out && (cli_has_extension(out, ".ply") || cli_has_extension(out, ".stl"))))
        return cli_usage_error("export", "--binary: only a .ply or .stl mesh has a binary form");
    return a->result ? parse_result_name(a) : CLI_OK;
}

/* Writes /results/NAME/DATASET (or its row --row) as text through o. */
static int export_result(elsa_context *ctx, const elsa_store *s, const export_args *a,
                         cli_out *o)
{
    int rank = 0;
    int64_t dims[ELSA_STORE_MAX_RANK];
    if (elsa_store_result_dims(ctx, s, a->rname, a->dname, &rank, dims))
        return cli_fail("export", ctx);
    int64_t width = 1;
    for (int i = 1; i < rank; i++)
        width *= dims[i];
    int64_t r0 = 0, nrows = dims[0];
    if (a->row_text) {
        char *end;
        long long v = strtoll(a->row_text, &end, 10);
        if (!*a->row_text || *end || v < 0 || v >= dims[0])
            return cli_error("export", CLI_INPUT, "%s: /results/%s/%s has rows 0..%lld, not '%s'",
                             a->store, a->rname, a->dname, (long long)dims[0] - 1, a->row_text);
        r0 = v;
        nrows = 1;
    }
    double *buf = malloc(sizeof(double) * (size_t)width);
    if (!buf)
        return cli_error("export", CLI_IO, "out of memory");
    int code = CLI_OK;
    if (cli_out_open(ctx, a->out ? a->out : "-", o))
        code = cli_fail("export", ctx);
    const int one_per_line = rank == 1 || a->row_text;
    for (int64_t r = r0; r < r0 + nrows && !code; r++) {
        if (elsa_store_result_read_rows(ctx, s, a->rname, a->dname, r, 1, buf)) {
            code = cli_fail("export", ctx);
            break;
        }
        for (int64_t j = 0; j < width; j++)
            fprintf(o->f, one_per_line ? "%.17g\n" : j + 1 < width ? "%.17g," : "%.17g\n",
                    buf[j]);
    }
    if (!code && cli_out_commit(ctx, o))
        code = cli_fail("export", ctx);
    free(buf);
    return code;
}

/* Writes row's mesh to a->out. */
static int export_mesh(elsa_context *ctx, const elsa_store *s, const export_args *a, int64_t row)
{
    elsa_mesh_file_write_options wo = elsa_mesh_file_write_options_default();
    wo.binary = a->binary;
    elsa_mesh *m = NULL;
    int code = CLI_OK;
    if (elsa_store_row_mesh(ctx, s, row, &m) || elsa_mesh_write(ctx, a->out, m, &wo))
        code = cli_fail("export", ctx);
    elsa_mesh_free(&m);
    return code;
}

/* Writes row's edge lengths or bending angles, one per line, through o. */
static int export_vector(elsa_context *ctx, const elsa_store *s, const export_args *a,
                         int64_t row, cli_out *o)
{
    const elsa_store_matrix which = a->lengths ? ELSA_STORE_LENGTHS : ELSA_STORE_BENDING;
    const int64_t w = elsa_store_row_width(s, which);
    double *buf = malloc(sizeof(double) * (size_t)w);
    if (!buf)
        return cli_error("export", CLI_IO, "out of memory");
    int code = CLI_OK;
    if (elsa_store_row(ctx, s, which, row, buf) || cli_out_open(ctx, a->out ? a->out : "-", o))
        code = cli_fail("export", ctx);
    for (int64_t e = 0; e < w && !code; e++)
        fprintf(o->f, "%.17g\n", buf[e]);
    if (!code && cli_out_commit(ctx, o))
        code = cli_fail("export", ctx);
    free(buf);
    return code;
}

/* A row's mesh, lengths or bending angles, then the note on stderr. */
static int export_row(elsa_context *ctx, const elsa_store *s, const export_args *a, cli_out *o)
{
    const int64_t row = resolve_row(ctx, s, a->row_text);
    if (row < 0)
        return cli_fail("export", ctx);
    int code = a->mesh_out ? export_mesh(ctx, s, a, row) : export_vector(ctx, s, a, row, o);
    if (!code && !a->quiet && a->out && strcmp(a->out, "-") != 0) {
        char name[ELSA_STORE_STRING_MAX] = "";
        elsa_store_row_name(ctx, s, row, name, sizeof name);
        fprintf(stderr, "elsa export: row %lld (%s) -> %s\n", (long long)row, name, a->out);
    }
    return code;
}

int elsa_cmd_export(int argc, char **argv)
{
    export_args a;
    memset(&a, 0, sizeof a);
    int code = parse(argc, argv, &a);
    if (code)
        return code < 0 ? CLI_OK : code;
    if ((code = cli_check_outputs("export", &a.store, 1, &a.out, 1)))
        return code;
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("export", CLI_IO, "out of memory");
    elsa_store *s = NULL;
    cli_out o;
    memset(&o, 0, sizeof o);
    if (elsa_store_open(ctx, a.store, ELSA_STORE_READ, NULL, &s))
        code = cli_fail("export", ctx);
    else
        code = a.result ? export_result(ctx, s, &a, &o) : export_row(ctx, s, &a, &o);
    cli_out_abort(&o);
    elsa_store_close(&s);
    elsa_context_free(&ctx);
    return code;
}
