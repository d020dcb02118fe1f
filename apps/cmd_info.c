/* elsa info: what a mesh file (or several) holds, and whether they share one
 * connectivity. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *info_help =
    "usage: elsa info [options] FILE...\n\n"
    "Describes mesh files (OBJ, OFF, PLY, STL): vertices V, edges E, faces F,\n"
    "boundary loops, connected components, genus, Euler characteristic and the\n"
    "edge-length range; then whether all files share one connectivity (the same\n"
    "V and the same faces in the same order) and, if not, the first difference.\n"
    "On shape-space stores (elsa import; HDF5 signature or .h5): N, V, E, F,\n"
    "labels with the count of each value, results, provenance, and temporary\n"
    "files that killed elsa processes left beside it.  Opening a store reads its\n"
    "names and labels; --verify also reads every row (lengths, bending angles,\n"
    "positions, sources) and every result, so that each chunk's checksum and\n"
    "each value is checked (a flipped bit is found here, not by a later command).\n\n"
    "options:\n"
    "  -t, --triangulate  split polygons into fans (v0 v1 v2), (v0 v2 v3), ...\n"
    "      --json         machine-readable output on stdout\n"
    "      --verify       stores: read and check every row and result\n"
    "      --progress     a line per step on stderr with the elapsed time\n"
    "                     (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet        no progress on stderr\n"
    "  -h, --help         this text\n\n"
    "exit status: 0 ok (also when the files differ in connectivity: that is\n"
    "reported, not an error), 1 usage, 2 a file is not a valid manifold triangle\n"
    "mesh or a store is damaged (found at open, or by --verify), 4 a file cannot\n"
    "be read.\n";

typedef struct mesh_summary {
    const char *path;
    elsa_mesh *mesh;
    elsa_topology *topo;
    double lmin, lmax, lmean;
    int32_t triangulated;
} mesh_summary;

static int summarise(elsa_context *ctx, const char *path, const elsa_mesh_file_read_options *ro,
                     mesh_summary *s)
{
    memset(s, 0, sizeof *s);
    s->path = path;
    elsa_mesh_file_read_info ri = {0};
    int rc = elsa_mesh_read(ctx, path, ro, &s->mesh, &ri);
    if (rc)
        return rc;
    s->triangulated = ri.triangulated;
    rc = elsa_topology_alloc(ctx, s->mesh->V, s->mesh->F, s->mesh->faces, &s->topo);
    if (rc)
        return elsa_error_prefix(ctx, "%s: ", path);
    double *L = elsa_malloc(ctx, (size_t)s->topo->E, sizeof *L);
    if (!L)
        return ELSA_ENOMEM;
    elsa_mesh_edge_lengths(s->topo, s->mesh->X, L);
    s->lmin = INFINITY;
    s->lmax = 0;
    double sum = 0;
    for (int32_t e = 0; e < s->topo->E; e++) {
        s->lmin = fmin(s->lmin, L[e]);
        s->lmax = fmax(s->lmax, L[e]);
        sum += L[e];
    }
    s->lmean = sum / s->topo->E;
    elsa_free(L);
    return ELSA_OK;
}

static void print_text(const mesh_summary *s)
{
    const elsa_topology *t = s->topo;
    printf("%s: V %d  E %d  F %d  components %d  boundary loops %d  genus %d  euler %d\n",
           s->path, t->V, t->E, t->F, t->n_components, t->n_boundary_loops, t->genus, t->euler);
    printf("  edge length min %.6g  mean %.6g  max %.6g", s->lmin, s->lmean, s->lmax);
    if (s->triangulated)
        printf("  (%d polygon%s triangulated)", s->triangulated, s->triangulated == 1 ? "" : "s");
    printf("\n");
}

static void print_json(const mesh_summary *s, int comma)
{
    const elsa_topology *t = s->topo;
    printf("    {\"file\": ");
    cli_json_string(stdout, s->path);
    printf(", \"V\": %d, \"E\": %d, \"F\": %d, \"components\": %d, \"boundary_loops\": %d, "
           "\"boundary_edges\": %d, \"genus\": %d, \"euler\": %d, \"edge_length\": {\"min\": "
           "%.17g, \"mean\": %.17g, \"max\": %.17g}, \"triangulated_polygons\": %d}%s\n",
           t->V, t->E, t->F, t->n_components, t->n_boundary_loops, t->n_boundary_edges, t->genus,
           t->euler, s->lmin, s->lmean, s->lmax, s->triangulated, comma ? "," : "");
}

/* Describes how b's connectivity differs from a's, or returns 0 when equal. */
static int describe_difference(const mesh_summary *a, const mesh_summary *b, char *msg,
                               size_t size)
{
    int32_t f = -1;
    int d = elsa_mesh_same_connectivity(a->mesh, b->mesh, &f);
    if (d == 1)
        snprintf(msg, size, "%s has V %d F %d, %s has V %d F %d", b->path, b->mesh->V,
                 b->mesh->F, a->path, a->mesh->V, a->mesh->F);
    else if (d == 2) {
        const int32_t *p = a->mesh->faces + 3 * f, *q = b->mesh->faces + 3 * f;
        snprintf(msg, size, "%s differs from %s first at face %d: (%d %d %d) instead of (%d %d %d)",
                 b->path, a->path, f, q[0], q[1], q[2], p[0], p[1], p[2]);
    }
    return d;
}

/* 1 when the files that were read share one connectivity, else 0 with the
 * first difference from the first of them in diff. */
static int shared_connectivity(const mesh_summary *s, int n, char *diff, size_t size)
{
    const mesh_summary *first = NULL;
    for (int i = 0; i < n; i++) {
        if (!s[i].topo)
            continue;
        if (!first)
            first = &s[i];
        else if (describe_difference(first, &s[i], diff, size))
            return 0;
    }
    return 1;
}

static void report_json(const mesh_summary *s, int n, int ok, int same, const char *diff)
{
    printf("{\n  \"files\": [\n");
    int k = 0;
    for (int i = 0; i < n; i++)
        if (s[i].topo)
            print_json(&s[i], ++k < ok);
    printf("  ],\n  \"read\": %d, \"failed\": %d, \"shared_connectivity\": %s", ok, n - ok,
           ok >= 1 && same ? "true" : "false");
    if (!same) {
        printf(",\n  \"difference\": ");
        cli_json_string(stdout, diff);
    }
    printf("\n}\n");
}

static void report_text(const mesh_summary *s, int n, int ok, int same, const char *diff)
{
    for (int i = 0; i < n; i++)
        if (s[i].topo)
            print_text(&s[i]);
    if (ok > 1 && same)
        printf("connectivity: all %d files share one connectivity\n", ok);
    else if (!same)
        printf("connectivity: differs: %s\n", diff);
}

typedef struct info_opts {
    elsa_mesh_file_read_options ro;
    int json, quiet, check, help;
    int n;        /* the files, */
    char **paths; /* paths[0..n-1] */
} info_opts;

/* Summarises every file into s (those that fail are reported and left
 * empty); *ok counts those read.  Returns the worst exit code. */
static int read_meshes(elsa_context *ctx, const info_opts *o, mesh_summary *s, int *ok)
{
    cli_progress prog;
    cli_progress_start(&prog, "info", o->n, o->quiet || o->n < 2);
    int code = CLI_OK;
    *ok = 0;
    for (int i = 0; i < o->n; i++) {
        elsa_context_clear(ctx);
        if (summarise(ctx, o->paths[i], &o->ro, &s[i])) {
            int e = cli_fail("info", ctx);
            if (e > code)
                code = e;
            elsa_mesh_free(&s[i].mesh);
            elsa_topology_free(&s[i].topo);
        } else
            ++*ok;
        cli_progress_step(&prog, i + 1);
    }
    cli_progress_end(&prog);
    return code;
}

/* Describes the mesh files: each one, then whether they share one
 * connectivity. */
static int run(const info_opts *o)
{
    mesh_summary *s = calloc((size_t)o->n, sizeof *s);
    elsa_context *ctx = elsa_context_alloc();
    if (!s || !ctx) {
        free(s);
        elsa_context_free(&ctx);
        return cli_error("info", CLI_IO, "out of memory");
    }
    int ok;
    const int code = read_meshes(ctx, o, s, &ok);
    char diff[512] = "";
    const int same = shared_connectivity(s, o->n, diff, sizeof diff);
    if (o->json)
        report_json(s, o->n, ok, same, diff);
    else
        report_text(s, o->n, ok, same, diff);
    for (int i = 0; i < o->n; i++) {
        elsa_mesh_free(&s[i].mesh);
        elsa_topology_free(&s[i].topo);
    }
    free(s);
    elsa_context_free(&ctx);
    return code;
}

/* The command line into o: CLI_OK (o->help set for --help, where parsing
 * stops) or the usage error. */
static int parse(int argc, char **argv, info_opts *o)
{
    static const struct option longopts[] = {
        {"triangulate", no_argument, NULL, 't'}, {"json", no_argument, NULL, 'j'},
        {"verify", no_argument, NULL, 'v'},
        {"quiet", no_argument, NULL, 'q'},       {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    *o = (info_opts){.ro = elsa_mesh_file_read_options_default()};
    int c;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "tqh", longopts)) != -1) {
        switch (c) {
        case 't': o->ro.triangulate = 1; break;
        case 'j': o->json = 1; break;
        case 'v': o->check = 1; break;
        case 'q': o->quiet = 1; break;
        case 'h': o->help = 1; return CLI_OK;
        default: return cli_unknown_option("info");
        }
    }
    o->n = argc - optind;
    o->paths = argv + optind;
    if (o->n < 1)
        return cli_usage_error("info", "no files given");
    return CLI_OK;
}

int elsa_cmd_info(int argc, char **argv)
{
    info_opts o;
    int code = parse(argc, argv, &o);
    if (code || o.help) {
        if (o.help)
            fputs(info_help, stdout);
        return code;
    }
    if (cli_is_store(o.paths[0]))
        return cli_info_store(o.n, o.paths, o.json, o.check);
    if (o.check)
        return cli_usage_error("info", "--verify is for stores: a mesh file is read whole "
                               "anyway");
    /* info writes nothing: the check only confirms that */
    code = cli_check_outputs("info", (const char *const *)o.paths, o.n, NULL, 0);
    return code ? code : run(&o);
}
