/* elsa import: mesh files of one connectivity into a shape-space store. */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"

static const char *import_help =
    "usage: elsa import -o STORE [options] FILE|FOLDER...\n\n"
    "Reads mesh files (OBJ, OFF, PLY, STL) that share one connectivity and writes\n"
    "them into one HDF5 shape-space store: the template topology (faces and the\n"
    "edge order), and per mesh its edge lengths, bending angles and positions.\n"
    "The first mesh is the template; every other mesh must have the same vertex\n"
    "count and the same faces, or it is refused with the file and the first face\n"
    "that differs.  A FOLDER contributes its mesh files, sorted by name.  Row\n"
    "names are the file names without extension and must be unique.\n\n"
    "The store is written under a temporary name and renamed when complete;\n"
    "--append works on a copy that replaces the store in one rename, so the\n"
    "store keeps either its old or all of its new rows, even if elsa is killed.\n\n"
    "options:\n"
    "  -o, --output STORE    the store to create (or to extend with --append)\n"
    "  -a, --append          add the meshes (and labels) to an existing STORE\n"
    "  -f, --force           replace an existing STORE instead of refusing\n"
    "  -l, --list FILE       also read mesh paths from FILE, one per line ('#'\n"
    "                        comments; relative paths are relative to FILE's folder)\n"
    "  -t, --triangulate     split polygons into fans (v0 v1 v2), (v0 v2 v3), ...\n"
    "                        (the same split in every mesh)\n"
    "  -r, --reorder         accept meshes listing the template's triangles in\n"
    "                        another order, rotation or winding, even where that\n"
    "                        winding disagrees with their neighbours' (faces are\n"
    "                        matched by their vertex sets and stored with the\n"
    "                        template's faces and orientation; the counts of faces\n"
    "                        moved, rotated and rewound are reported)\n"
    "      --drop-duplicates repair the template's duplicated faces (faces with\n"
    "                        the vertex set of another): where the surface is\n"
    "                        complete without them (an edge of theirs has two\n"
    "                        other faces) all faces of the set are dropped, else\n"
    "                        one is kept, wound like its neighbours; vertices only\n"
    "                        dropped faces used are removed\n"
    "      --split-pinched   split each pinched vertex (its faces, joined across\n"
    "                        edges of two faces, form more than one fan) into one\n"
    "                        vertex per fan; an edge where two sheets cross is\n"
    "                        split at its lower vertex\n"
    "                        The repairs are decided on the first mesh and made\n"
    "                        identically in every mesh (which must list the same\n"
    "                        triangles); the store records them in\n"
    "                        /topology/source (the file's triangles, and for each\n"
    "                        store vertex and face the file's one), so the store's\n"
    "                        V, F and vertex ids are the repaired mesh's: exported\n"
    "                        and computed meshes have them.  --append to such a\n"
    "                        store repairs the new meshes the same way.\n"
    "  -L, --labels CSV      labels: header 'name,<key>,...', one line per mesh;\n"
    "                        name is the file name with or without extension (with\n"
    "                        --append also a name already in the store); every\n"
    "                        line must name a mesh, meshes without a line get \"\"\n"
    "      --deflate N       compression level 0-9 of the shape matrices (default 0:\n"
    "                        off; float64 shapes compress only to ~86%)\n"
    "      --json            machine-readable summary on stdout\n"
    "      --progress        a line per step on stderr with the elapsed time\n"
    "                        (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet           no progress or summary\n"
    "  -h, --help            this text\n\n"
    "exit status: 0 ok, 1 usage (also: STORE exists without --append/--force),\n"
    "2 bad input (a mesh, its connectivity, the labels CSV, an existing store;\n"
    "duplicated faces or pinched vertices of the first mesh without the option\n"
    "that repairs them: the message counts them and names it),\n"
    "4 I/O failure.  On any error the store is left as it was.\n";

typedef struct input {
    char *path;
    char *name;   /* file name without folder and extension */
    char *base;   /* file name with extension */
} input;

typedef struct input_list {
    input *v;
    size_t n, cap;
} input_list;

static int add_input(input_list *l, const char *path)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 64;
        input *v = realloc(l->v, cap * sizeof *v);
        if (!v)
            return -1;
        l->v = v;
        l->cap = cap;
    }
    input *in = &l->v[l->n];
    in->path = strdup(path);
    if (!in->path)
        return -1;
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    in->base = strdup(base);
    in->name = strdup(base);
    if (!in->base || !in->name) {
        free(in->path);
        free(in->base);
        free(in->name);
        return -1;
    }
    char *dot = strrchr(in->name, '.');
    if (dot && dot != in->name)
        *dot = '\0';
    l->n++;
    return 0;
}

static void free_inputs(input_list *l)
{
    for (size_t i = 0; i < l->n; i++) {
        free(l->v[i].path);
        free(l->v[i].name);
        free(l->v[i].base);
    }
    free(l->v);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Adds the mesh files of a folder, sorted by name. */
static int add_folder(input_list *l, const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return cli_error("import", CLI_IO, "%s: cannot open folder: %s", dir, strerror(errno));
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    int code = CLI_OK;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.' || !elsa_mesh_file_supported(e->d_name))
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char **v = realloc(names, cap * sizeof *v);
            if (!v) {
                code = cli_error("import", CLI_IO, "out of memory");
                break;
            }
            names = v;
        }
        if (!(names[n] = strdup(e->d_name))) {
            code = cli_error("import", CLI_IO, "out of memory");
            break;
        }
        n++;
    }
    closedir(d);
    if (!code && n == 0)
        code = cli_error("import", CLI_INPUT, "%s: no mesh files (.obj .off .ply .stl) in folder",
                         dir);
    qsort(names, n, sizeof *names, cmp_str);
    size_t dl = strlen(dir);
    for (size_t i = 0; i < n && !code; i++) {
        char *p = malloc(dl + strlen(names[i]) + 2);
        if (!p) {
            code = cli_error("import", CLI_IO, "out of memory");
            break;
        }
        sprintf(p, "%s%s%s", dir, dl && dir[dl - 1] == '/' ? "" : "/", names[i]);
        if (add_input(l, p))
            code = cli_error("import", CLI_IO, "out of memory");
        free(p);
    }
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return code;
}

static int add_path(input_list *l, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return cli_error("import", CLI_IO, "%s: %s", path, strerror(errno));
    if (S_ISDIR(st.st_mode))
        return add_folder(l, path);
    return add_input(l, path) ? cli_error("import", CLI_IO, "out of memory") : CLI_OK;
}

/* Adds the paths listed in file (one per line). */
static int add_list(input_list *l, const char *list)
{
    FILE *f = fopen(list, "r");
    if (!f)
        return cli_error("import", CLI_IO, "%s: cannot open list: %s", list, strerror(errno));
    const char *slash = strrchr(list, '/');
    size_t dl = slash ? (size_t)(slash - list) + 1 : 0;
    char *line = NULL;
    size_t lcap = 0;
    int code = CLI_OK, got;
    long lineno = 0;
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        code = cli_error("import", CLI_IO, "out of memory");
    while (!code && (got = cli_getline(ctx, f, list, &line, &lcap, &lineno)) != 0) {
        if (got < 0) {
            code = cli_fail("import", ctx);
            break;
        }
        size_t n = strlen(line);
        if (n >= 4096) {
            code = cli_error("import", CLI_INPUT, "%s: line %ld: a path longer than 4095 bytes",
                             list, lineno);
            break;
        }
        while (n && (line[n - 1] == ' ' || line[n - 1] == '\t'))
            line[--n] = '\0';
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p || *p == '#')
            continue;
        char full[8192];
        if (*p == '/' || dl == 0)
            snprintf(full, sizeof full, "%s", p);
        else
            snprintf(full, sizeof full, "%.*s%s", (int)dl, list, p);
        code = add_path(l, full);
    }
    free(line);
    elsa_context_free(&ctx);
    fclose(f);
    return code;
}

/* Which input a labels-CSV name refers to (with or without extension). */
static long find_input(const input_list *l, const char *name)
{
    for (size_t i = 0; i < l->n; i++)
        if (!strcmp(l->v[i].name, name) || !strcmp(l->v[i].base, name))
            return (long)i;
    return -1;
}

#define IMPORT_MAX_LISTS 64

typedef struct import_opts {
    const char *output, *labels;
    const char *lists[IMPORT_MAX_LISTS]; /* --list files */
    int nlists, first_path;              /* argv[first_path..]: files and folders */
    int append, force, reorder, json, quiet;
    elsa_mesh_file_read_options ro;
    elsa_manifold_options mo;
    elsa_store_options so;
} import_opts;

/* The command line as one string, cut at about 16 KiB. */
static char *join_args(int argc, char **argv)
{
    size_t cap = 16384, used = 0;
    char *s = malloc(cap + 8);
    if (!s)
        return NULL;
    strcpy(s, "elsa ");
    used = 5;
    for (int i = 0; i < argc; i++) {
        size_t n = strlen(argv[i]);
        if (used + n + 2 > cap) {
            strcpy(s + used, " ...");
            break;
        }
        if (i)
            s[used++] = ' ';
        memcpy(s + used, argv[i], n + 1);
        used += n;
    }
    return s;
}

/* Starts the store with the manifold of the template mesh m (repaired as
 * the options allow; the repair recorded in the store). */
static int start_store(elsa_context *ctx, const import_opts *o, const char *path,
                       const elsa_mesh *m, elsa_store **s, elsa_manifold **man)
{
    elsa_topology *t = NULL;
    elsa_manifold_defects found = {0, 0};
    if (elsa_manifold_alloc(ctx, m->V, m->F, m->faces, &o->mo, man, &t, &found)) {
        const int dups = found.duplicated > 0 && !o->mo.drop_duplicates;
        const int pins = found.pinched > 0 && !o->mo.split_pinched;
        if (elsa_context_status(ctx) == ELSA_EINPUT && (dups || pins)) {
            const int many = dups ? found.duplicated > 1 : found.pinched > 1;
            return cli_error("import", CLI_INPUT, "%s: %s; %s%s%s, identically in every mesh",
                             path, elsa_context_message(ctx),
                             dups && pins ? "--drop-duplicates --split-pinched repair them"
                             : dups       ? "--drop-duplicates drops "
                                          : "--split-pinched splits ",
                             dups && pins ? "" : many ? "them" : "it",
                             pins && !dups ? " into one vertex per fan" : "");
        }
        elsa_error_prefix(ctx, "%s: not usable as the template: ", path);
        return cli_fail("import", ctx);
    }
    int rc = elsa_store_create(ctx, o->output, t, &o->so, s);
    elsa_topology_free(&t);
    if (!rc)
        cli_note_stale("import", *s);
    if (!rc && !elsa_manifold_is_identity(*man))
        rc = elsa_store_source_set(ctx, *s, *man);
    return rc ? cli_fail("import", ctx) : CLI_OK;
}

/* What a run holds; import_free releases it (an uncommitted store is
 * discarded). */
typedef struct import_run {
    elsa_context *ctx;
    elsa_store *s;
    elsa_store_label_table *lt;
    elsa_mesh *m;
    elsa_store_reader *reader;
    elsa_manifold *man;
    char **paths;
    int64_t *csv_row;          /* the store row of each labels line */
    elsa_store_match total;    /* faces matched to the template, over the meshes */
    int32_t triangulated;      /* polygons split into fans */
} import_run;

static void import_free(import_run *u)
{
    elsa_store_reader_free(&u->reader);
    elsa_manifold_free(&u->man);
    free(u->paths);
    elsa_mesh_free(&u->m);
    elsa_store_close(&u->s);
    elsa_store_label_table_free(&u->lt);
    free(u->csv_row);
    elsa_context_free(&u->ctx);
}

/* Row names a store can hold, unique among the inputs. */
static int check_names(const input_list *in)
{
    for (size_t i = 0; i < in->n; i++)
        if (strlen(in->v[i].name) < ELSA_STORE_STRING_MAX &&
            !elsa_store_text_valid(in->v[i].name, 1)) {
            char e[4200];
            return cli_error("import", CLI_INPUT, "%s: the file name is not UTF-8 text without "
                             "control characters, which a store's row names are: rename the "
                             "file", cli_escape(in->v[i].path, e, sizeof e));
        }
    for (size_t i = 0; i < in->n; i++)
        for (size_t j = 0; j < i; j++)
            if (!strcmp(in->v[i].name, in->v[j].name))
                return cli_error("import", CLI_INPUT,
                                 "%s and %s give the same row name '%s'; rename one",
                                 in->v[j].path, in->v[i].path, in->v[i].name);
    return CLI_OK;
}

/* --append: the store opened for update, none of the names in it yet. */
static int open_for_append(const import_opts *o, const input_list *in, import_run *u)
{
    if (elsa_store_open(u->ctx, o->output, ELSA_STORE_UPDATE, &o->so, &u->s))
        return cli_fail("import", u->ctx);
    cli_note_stale("import", u->s);
    for (size_t i = 0; i < in->n; i++) {
        int64_t row;
        if (elsa_store_row_index(u->ctx, u->s, in->v[i].name, &row) == ELSA_OK)
            return cli_error("import", CLI_INPUT, "%s: row name '%s' is already in %s (row %lld)",
                             in->v[i].path, in->v[i].name, o->output, (long long)row);
        elsa_context_clear(u->ctx);
    }
    return CLI_OK;
}

/* The store row of every labels line: a mesh of this import or, appending,
 * a row of the store. */
static int label_rows(const import_opts *o, const input_list *in, import_run *u)
{
    const elsa_store_label_table *lt = u->lt;
    u->csv_row = calloc((size_t)lt->n_rows + 1, sizeof *u->csv_row);
    if (!u->csv_row)
        return cli_error("import", CLI_IO, "out of memory");
    for (int64_t r = 0; r < lt->n_rows; r++) {
        long k = find_input(in, lt->names[r]);
        int64_t row = -1;
        if (k >= 0)
            row = (u->s ? elsa_store_N(u->s) : 0) + k;
        else if (u->s && elsa_store_row_index(u->ctx, u->s, lt->names[r], &row) != ELSA_OK)
            row = -1;
        elsa_context_clear(u->ctx);
        if (row < 0)
            return cli_error("import", CLI_INPUT,
                             "%s: line %lld: '%s' names no mesh of this import%s", o->labels,
                             (long long)lt->lines[r], lt->names[r],
                             u->s ? " nor a row of the store" : "");
        u->csv_row[r] = row;
    }
    return CLI_OK;
}

/* One mesh appended to the store (started from it when it is the first);
 * a failure ends the progress display before its message, as it comes. */
static int append_one(const import_opts *o, const input *in, import_run *u, cli_progress *prog)
{
    elsa_mesh_file_read_info ri = {0, 0};
    if (elsa_store_reader_next(u->ctx, u->reader, &u->m, &ri) || !u->m) {
        cli_progress_end(prog);
        return cli_fail("import", u->ctx);
    }
    u->triangulated += ri.triangulated;
    int code;
    if (!u->s && (code = start_store(u->ctx, o, in->path, u->m, &u->s, &u->man))) {
        cli_progress_end(prog); /* the first mesh is the template */
        return code;
    }
    elsa_store_match mt = {0, 0, 0};
    if (elsa_store_append_mesh(u->ctx, u->s, in->name, u->m, in->path, o->reorder, &mt)) {
        if (elsa_context_status(u->ctx) == ELSA_EINPUT)
            elsa_error_prefix(u->ctx, "%s: ", in->path);
        cli_progress_end(prog);
        return cli_fail("import", u->ctx);
    }
    if (mt.moved || mt.rotated || mt.reversed) {
        if (!o->quiet && !o->json)
            fprintf(stderr,
                    "elsa import: %s: faces matched to the template: %d at another index, "
                    "%d rotated, %d with the opposite winding\n",
                    in->path, mt.moved, mt.rotated, mt.reversed);
        u->total.moved += mt.moved;
        u->total.rotated += mt.rotated;
        u->total.reversed += mt.reversed;
    }
    elsa_mesh_free(&u->m);
    return CLI_OK;
}

/* Every mesh read (parsed ahead in a background thread) and appended. */
static int append_meshes(const import_opts *o, const input_list *in, import_run *u)
{
    u->paths = malloc((in->n + 1) * sizeof *u->paths);
    if (!u->paths)
        return cli_error("import", CLI_IO, "out of memory");
    for (size_t i = 0; i < in->n; i++)
        u->paths[i] = in->v[i].path;
    if (elsa_store_reader_alloc(u->ctx, (const char *const *)u->paths, (int64_t)in->n, &o->ro, 2,
                                &u->reader))
        return cli_fail("import", u->ctx);
    cli_progress prog;
    cli_progress_start(&prog, "import", (long)in->n, o->quiet);
    for (size_t i = 0; i < in->n; i++) {
        int code = append_one(o, &in->v[i], u, &prog);
        if (code)
            return code;
        cli_progress_step(&prog, (long)i + 1);
    }
    cli_progress_end(&prog);
    if (!u->s) /* unreachable: elsa_cmd_import checks that there are inputs */
        return cli_usage_error("import", "no mesh files given");
    return CLI_OK;
}

/* The labels of every line set on its row. */
static int set_labels(const import_opts *o, import_run *u)
{
    const elsa_store_label_table *lt = u->lt;
    for (int64_t r = 0; r < lt->n_rows; r++)
        for (int32_t k = 0; k < lt->n_keys; k++)
            if (elsa_store_label_set(u->ctx, u->s, lt->keys[k], u->csv_row[r],
                                     lt->values[r * lt->n_keys + k])) {
                elsa_error_prefix(u->ctx, "%s: line %lld: ", o->labels, (long long)lt->lines[r]);
                return cli_fail("import", u->ctx);
            }
    return CLI_OK;
}

/* The command line, the options and the input count as provenance. */
static int record_provenance(const import_opts *o, size_t n_inputs, import_run *u, int argc,
                             char **argv)
{
    char *cmdline = join_args(argc, argv);
    char options[512];
    snprintf(options, sizeof options,
             "triangulate=%d reorder=%d drop_duplicates=%d split_pinched=%d append=%d "
             "deflate=%d%s%s",
             o->ro.triangulate, o->reorder, o->mo.drop_duplicates, o->mo.split_pinched,
             o->append, o->so.deflate, o->labels ? " labels=" : "", o->labels ? o->labels : "");
    char count[64];
    snprintf(count, sizeof count, "%zu", n_inputs);
    int rc = elsa_store_provenance_set(u->ctx, u->s, "command", cmdline ? cmdline : "elsa import");
    if (!rc)
        rc = elsa_store_provenance_set(u->ctx, u->s, "options", options);
    if (!rc)
        rc = elsa_store_provenance_set(u->ctx, u->s, "inputs", count);
    free(cmdline);
    return rc;
}

/* What the report tells, taken from the store before it is committed. */
typedef struct import_summary {
    int64_t N, added, labels;
    int32_t V, E, F;
    elsa_manifold rep; /* the counts of the repair (none: zeros, source V and F) */
    char repair[256];  /* the repair in words, or "" */
} import_summary;

static void summarise(const elsa_store *s, int64_t added, const elsa_store_label_table *lt,
                      import_summary *sum)
{
    memset(sum, 0, sizeof *sum);
    sum->N = elsa_store_N(s);
    sum->added = added;
    sum->labels = lt ? (long long)lt->n_rows : 0LL;
    sum->V = elsa_store_V(s);
    sum->E = elsa_store_E(s);
    sum->F = elsa_store_F(s);
    const elsa_manifold *src = elsa_store_source(s);
    if (src) {
        sum->rep = *src;
        cli_describe_repair(src, sum->repair, sizeof sum->repair);
    } else {
        sum->rep.source_V = sum->V;
        sum->rep.source_F = sum->F;
    }
}

static void import_print(const import_opts *o, const import_run *u, const import_summary *m,
                         double secs)
{
    const elsa_manifold *r = &m->rep;
    if (o->json) {
        printf("{\"store\": ");
        cli_json_string(stdout, o->output);
        printf(", \"added\": %lld, \"N\": %lld, \"V\": %d, \"E\": %d, \"F\": %d, \"appended\": %s, "
               "\"triangulated_polygons\": %d, \"faces_moved\": %d, \"faces_rotated\": %d, "
               "\"faces_reversed\": %d, \"source_V\": %d, \"source_F\": %d, "
               "\"duplicated_faces\": %d, \"dropped_faces\": %d, \"removed_vertices\": %d, "
               "\"pinched_vertices\": %d, \"added_vertices\": %d, \"labels\": %lld, "
               "\"seconds\": %.3f}\n",
               (long long)m->added, (long long)m->N, m->V, m->E, m->F,
               o->append ? "true" : "false", u->triangulated, u->total.moved, u->total.rotated,
               u->total.reversed, r->source_V, r->source_F, r->duplicated, r->dropped,
               r->removed, r->pinched, r->added, (long long)m->labels, secs);
    } else if (!o->quiet) {
        printf("%s: %s %lld shape%s (N %lld, V %d, E %d, F %d)", o->output,
               o->append ? "appended" : "imported", (long long)m->added,
               m->added == 1 ? "" : "s", (long long)m->N, m->V, m->E, m->F);
        if (u->lt)
            printf(", labels for %lld", (long long)m->labels);
        printf(" in %.2f s\n", secs);
        if (m->repair[0])
            printf("  repaired as the template file: %s\n", m->repair);
    }
}

static int run_steps(const import_opts *o, const input_list *in, import_run *u, int argc,
                     char **argv)
{
    double t0 = cli_now();
    int code = check_names(in);
    if (!code && o->labels && elsa_store_label_table_read(u->ctx, o->labels, &u->lt))
        code = cli_fail("import", u->ctx);
    if (!code && o->append)
        code = open_for_append(o, in, u);
    if (!code && u->lt)
        code = label_rows(o, in, u);
    if (!code)
        code = append_meshes(o, in, u);
    if (!code && u->lt)
        code = set_labels(o, u);
    if (code)
        return code;
    elsa_store_reader_free(&u->reader);
    int rc = record_provenance(o, in->n, u, argc, argv);
    import_summary sum;
    summarise(u->s, (int64_t)in->n, u->lt, &sum);
    if (!rc)
        rc = elsa_store_commit(u->ctx, &u->s);
    if (rc)
        return cli_fail("import", u->ctx);
    import_print(o, u, &sum, cli_now() - t0);
    return CLI_OK;
}

static int run_import(const import_opts *o, const input_list *in, int argc, char **argv)
{
    import_run u;
    memset(&u, 0, sizeof u);
    u.ctx = elsa_context_alloc();
    if (!u.ctx)
        return cli_error("import", CLI_IO, "out of memory");
    int code = run_steps(o, in, &u, argc, argv);
    import_free(&u);
    return code;
}

/* Parses argv into o: CLI_OK, -1 after --help, or the exit code of a usage
 * error (printed). */
static int import_parse(int argc, char **argv, import_opts *o)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, {"append", no_argument, NULL, 'a'},
        {"force", no_argument, NULL, 'f'},        {"list", required_argument, NULL, 'l'},
        {"triangulate", no_argument, NULL, 't'},  {"reorder", no_argument, NULL, 'r'},
        {"labels", required_argument, NULL, 'L'}, {"deflate", required_argument, NULL, 'z'},
        {"json", no_argument, NULL, 'j'},         {"quiet", no_argument, NULL, 'q'},
        {"drop-duplicates", no_argument, NULL, 'D'}, {"split-pinched", no_argument, NULL, 'P'},
        {"help", no_argument, NULL, 'h'},         {NULL, 0, NULL, 0}};
    int c;
    optind = 1;
    while ((c = cli_getopt(argc, argv, "o:afl:trL:qh", longopts)) != -1) {
        switch (c) {
        case 'o': o->output = optarg; break;
        case 'a': o->append = 1; break;
        case 'f': o->force = 1; break;
        case 'l':
            if (o->nlists == IMPORT_MAX_LISTS)
                return cli_usage_error("import", "more than 64 --list files");
            o->lists[o->nlists++] = optarg;
            break;
        case 't': o->ro.triangulate = 1; break;
        case 'r': o->reorder = 1; break;
        case 'D': o->mo.drop_duplicates = 1; break;
        case 'P': o->mo.split_pinched = 1; break;
        case 'L': o->labels = optarg; break;
        case 'z': {
            char *end;
            long v = strtol(optarg, &end, 10);
            if (*end || v < 0 || v > 9)
                return cli_usage_error("import", "--deflate wants a level 0-9, not '%s'", optarg);
            o->so.deflate = (int)v;
            break;
        }
        case 'j': o->json = 1; break;
        case 'q': o->quiet = 1; break;
        case 'h': fputs(import_help, stdout); return -1;
        default: return cli_unknown_option("import");
        }
    }
    o->first_path = optind;
    return CLI_OK;
}

/* -o with --append or --force against what is there. */
static int check_store(import_opts *o)
{
    if (!o->output)
        return cli_usage_error("import", "no output store given (-o STORE)");
    if (o->append && o->force)
        return cli_usage_error("import", "--append and --force exclude each other");
    struct stat st;
    int exists = stat(o->output, &st) == 0;
    if (o->append && !exists)
        return cli_error("import", CLI_IO, "%s: cannot append: %s (drop --append to create it)",
                         o->output, strerror(errno));
    if (!o->append && exists && !o->force)
        return cli_usage_error("import", "%s exists; use --append to add to it or --force to "
                                         "replace it",
                               o->output);
    o->so.overwrite = o->force;
    return CLI_OK;
}

/* The mesh files of the lists and the arguments, in that order. */
static int gather_inputs(const import_opts *o, int argc, char **argv, input_list *in)
{
    int code = CLI_OK;
    for (int i = 0; i < o->nlists && !code; i++)
        code = add_list(in, o->lists[i]);
    for (int i = o->first_path; i < argc && !code; i++)
        code = add_path(in, argv[i]);
    if (!code && in->n == 0 && !(o->append && o->labels))
        code = cli_usage_error("import", "no mesh files given");
    return code;
}

/* The meshes, the labels and the lists against the store. */
static int check_files(const import_opts *o, const input_list *in)
{
    const char **files = malloc(sizeof *files * (in->n + (size_t)o->nlists + 1));
    if (!files)
        return cli_error("import", CLI_IO, "out of memory");
    size_t nf = 0;
    for (size_t i = 0; i < in->n; i++)
        files[nf++] = in->v[i].path;
    for (int i = 0; i < o->nlists; i++)
        files[nf++] = o->lists[i];
    files[nf++] = o->labels;
    int code = cli_check_outputs("import", files, (int)nf, &o->output, 1);
    free(files);
    return code;
}

int elsa_cmd_import(int argc, char **argv)
{
    import_opts o;
    memset(&o, 0, sizeof o);
    o.ro = elsa_mesh_file_read_options_default();
    o.ro.keep_defects = 1; /* the template's topology is checked (and repaired) here */
    o.so = elsa_store_options_default();
    o.mo = elsa_manifold_options_default();
    int code = import_parse(argc, argv, &o);
    if (!code)
        code = check_store(&o);
    if (code)
        return code < 0 ? CLI_OK : code;
    input_list in = {NULL, 0, 0};
    code = gather_inputs(&o, argc, argv, &in);
    if (!code)
        code = check_files(&o, &in);
    if (!code)
        code = run_import(&o, &in, argc, argv);
    free_inputs(&in);
    return code;
}
