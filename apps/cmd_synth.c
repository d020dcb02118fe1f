/* elsa synth: synthetic mesh sets with known truth (datasets-synthetic/). */
#define _XOPEN_SOURCE 700 /* nftw */
#include <dirent.h>
#include <errno.h>
#include <ftw.h>
#include <getopt.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "synth.h"

static const char *synth_help =
    "usage: elsa synth <kind> [options] -o DIR\n\n"
    "Generates a set of meshes with ONE shared connectivity and known truth, plus\n"
    "DIR/labels.csv (header 'name,<key>,...'; name = file name without extension).\n"
    "Deterministic for a given --seed.\n\n"
    "kinds:\n"
    "  faces         open face-like surfaces: subjects x expressions (neutral, happy,\n"
    "                angry), true identity and intensity in the labels\n"
    "  ict           subjects composed from the ICT face model (the packed copy\n"
    "                shipped with elsa, or --model FILE.h5|DIR)\n"
    "  barbell       round and box ends x two bar lengths, one connectivity\n"
    "  arm           capped cylinder: straight, LBS-bent elbow, length-preserving bend\n"
    "  bend          ellipsoids from geodesic spheres, straight to bent (benchmarks)\n"
    "  torus-barrel  quad torus with random diagonals, and stretched into a barrel\n"
    "  icosahedron   regular icosahedron and one vertex pushed in (same lengths)\n\n"
    "options (all kinds):\n"
    "  -o, --output DIR     the folder to create (refused when it exists and is not\n"
    "                       empty, unless --force); written as DIR.tmp-XXXXXX, then\n"
    "                       renamed, so DIR is never half-written\n"
    "      --force          replace an existing non-empty DIR\n"
    "      --seed N         random seed (default 1)\n"
    "      --format F       ply (binary, exact doubles: the fast default), obj, off\n"
    "      --progress       a line per step on stderr with the elapsed time\n"
    "                       (on a terminal: a bar, without --progress)\n"
    "  -q, --quiet          no progress or summary\n"
    "  -h, --help           this text; 'elsa synth <kind> --help' for a kind\n\n"
    "exit status: 0 ok, 1 usage (unknown kind, bad option value, DIR exists and is\n"
    "not empty), 2 bad model files, 4 I/O failure (cannot write, ICT model\n"
    "missing).\n";

static const char *faces_help =
    "usage: elsa synth faces [options] -o DIR\n\n"
    "Open face-like surfaces (one boundary loop) on one hexagonal-lattice\n"
    "triangulation (V = 3k(k+1)+1, no slivers): a base head, identity parameters\n"
    "width, nose, chin, cheeks, brow drawn N(0,1) per subject, and expressions\n"
    "happy (mouth corners up and back, cheeks raised) and angry (brows down and\n"
    "together, mouth pressed) at a per-subject intensity ~ U[0.5, 1].\n"
    "Files s0000_neutral, s0000_happy, ...; labels subject, expression, intensity\n"
    "(0 for neutral), width, nose, chin, cheeks, brow (the truth, %.17g).\n\n"
    "options:\n"
    "      --subjects N       number of subjects (default 10)\n"
    "      --expressions L    comma list of neutral,happy,angry (default all)\n"
    "      --vertices N       approximate vertex count (default 10000; 58327 is\n"
    "                         the paper's face size; 19 .. 200000)\n"
    "  plus -o, --force, --seed, --format, -q (see 'elsa synth --help')\n";

static const char *ict_help =
    "usage: elsa synth ict [options] -o DIR\n"
    "       elsa synth ict --model DIR --pack FILE.h5\n\n"
    "Subjects of the ICT face model (11,248 vertices: face, head and neck; MIT\n"
    "licence, USC ICT's ICT-FaceKit): neutral + sum_i w_i (identity_i - neutral),\n"
    "w_i ~ N(0,1); happy adds t (mouthSmile_L/R + cheekSquint_L/R), angry adds\n"
    "t (browDown_L/R + noseSneer_L/R + mouthFrown_L/R), t ~ U[0.5, 1] per subject\n"
    "and expression (each shape taken relative to neutral).  The quads are\n"
    "triangulated as fans, the same for all.  Labels subject, expression,\n"
    "intensity, w00, w01, ...\n\n"
    "The model: elsa's packed copy (data/ict-face/ict-face.h5 in the source tree,\n"
    "<datadir>/elsa/ict-face.h5 once installed: the neutral mesh, 30 identity\n"
    "modes and 14 expression shapes, lossless), or the ICT-FaceKit folder of\n"
    "OBJs (neutral.obj, identity000.obj, ..., mouthSmile_L.obj, ...).  --pack\n"
    "writes such a folder as one packed file (HDF5, int32 millionths, shuffled\n"
    "and deflated) and generates nothing.\n\n"
    "options:\n"
    "      --model PATH       the packed model file or the ICT-FaceKit folder\n"
    "                         (default: the packed copy shipped with elsa)\n"
    "      --pack FILE.h5     pack the --model folder into FILE.h5\n"
    "      --subjects N       number of subjects (default 10)\n"
    "      --expressions L    comma list of neutral,happy,angry (default all)\n"
    "      --identities K     identity modes used (default all: 30)\n"
    "  plus -o, --force, --seed, --format, -q\n";

static const char *barbell_help =
    "usage: elsa synth barbell [options] -o DIR\n\n"
    "Four closed barbells with one connectivity (a tube of rings with two poles):\n"
    "round_short, round_long, box_short, box_long.  Round ends are unit spheres,\n"
    "box ends rounded cubes (p-norm balls, p = 8); the bar has radius 0.35 and\n"
    "length 1.5 or 3.  The bar vertices are identical for the same bar length;\n"
    "only the ends differ.  Labels ends, bar, bar_length.\n\n"
    "options:\n"
    "      --vertices N       approximate vertex count (default 2500)\n"
    "  plus -o, --force, --format, -q\n";

static const char *arm_help =
    "usage: elsa synth arm [options] -o DIR\n\n"
    "A capped cylinder (radius 0.5, length 10 plus hemispherical caps), three\n"
    "poses with one connectivity: straight; lbs, bent at the elbow by linear blend\n"
    "skinning (the joint collapses); bend, bent by an arc bend of the axis over\n"
    "|x| < 2.5 with rigid cross-sections.  The arc bend changes no edge length by\n"
    "more than r/rho + (l_max/rho)^2/8 relative (rho = 5/angle): 0.157 at 90\n"
    "degrees, exact outside the bend region and around the cross-sections.\n"
    "Labels pose, angle, max_rel_change (measured), bound.\n\n"
    "options:\n"
    "      --vertices N       approximate vertex count (default 2500, the paper's arm)\n"
    "      --angle DEG        elbow angle (default 90, 0 .. 180)\n"
    "  plus -o, --force, --format, -q\n";

static const char *bend_help =
    "usage: elsa synth bend [options] -o DIR\n\n"
    "Closed elongated ellipsoids (semi-axes 2.5, 1, 0.8) from geodesic spheres of\n"
    "frequency k (V = 10k^2 + 2, k nearest to --vertices: 2500 -> 2562, 10000 ->\n"
    "10242, 16000 -> 16002, 58000 -> 57762), bent along their long axis in\n"
    "--steps poses from straight to --angle.  Files bend000, bend001, ...;\n"
    "labels angle, open.\n\n"
    "options:\n"
    "      --vertices N       approximate vertex count (default 2500)\n"
    "      --angle DEG        final bend angle (default 90, 0 .. 180)\n"
    "      --steps N          poses (default 2: straight and bent)\n"
    "      --open             cut away one end (x > 2): one boundary loop\n"
    "  plus -o, --force, --format, -q\n";

static const char *torus_help =
    "usage: elsa synth torus-barrel [options] -o DIR\n\n"
    "A torus (R 1, r 0.4) of nu x nv quads, each split by a random diagonal\n"
    "(seeded), and the same mesh with z scaled by --stretch: a tall barrel (the\n"
    "paper's section 6 failure case).  Files torus, barrel; labels shape, stretch.\n\n"
    "options:\n"
    "      --vertices N       approximate vertex count (default 2500)\n"
    "      --stretch S        z scale of the barrel (default 4)\n"
    "  plus -o, --force, --seed, --format, -q\n";

static const char *ico_help =
    "usage: elsa synth icosahedron [options] -o DIR\n\n"
    "The paper's Fig. 1 pair: the regular icosahedron (circumradius 1) and the\n"
    "same with one vertex reflected through the plane of its five neighbours\n"
    "(pushed in).  All 30 edge lengths agree, the embeddings differ.  Files\n"
    "regular, pushed; labels shape, volume.\n\n"
    "options: -o, --force, --format, -q\n";

enum kind { K_FACES, K_ICT, K_BARBELL, K_ARM, K_BEND, K_TORUS, K_ICO, K_COUNT };

/* option bits: which kinds take which options */
enum {
    O_SEED = 1 << 0, O_VERT = 1 << 1, O_SUBJ = 1 << 2, O_EXPR = 1 << 3, O_MODEL = 1 << 4,
    O_IDS = 1 << 5, O_ANGLE = 1 << 6, O_STEPS = 1 << 7, O_OPEN = 1 << 8, O_STRETCH = 1 << 9,
    O_PACK = 1 << 10
};

static const struct {
    const char *name;
    const char **help;
    unsigned allowed;
} kinds[K_COUNT] = {
    [K_FACES] = {"faces", &faces_help, O_SEED | O_VERT | O_SUBJ | O_EXPR},
    [K_ICT] = {"ict", &ict_help, O_SEED | O_SUBJ | O_EXPR | O_MODEL | O_IDS | O_PACK},
    [K_BARBELL] = {"barbell", &barbell_help, O_SEED | O_VERT},
    [K_ARM] = {"arm", &arm_help, O_SEED | O_VERT | O_ANGLE},
    [K_BEND] = {"bend", &bend_help, O_SEED | O_VERT | O_ANGLE | O_STEPS | O_OPEN},
    [K_TORUS] = {"torus-barrel", &torus_help, O_SEED | O_VERT | O_STRETCH},
    [K_ICO] = {"icosahedron", &ico_help, O_SEED},
};

static const char *const option_name[] = {"--seed",  "--vertices", "--subjects", "--expressions",
                                          "--model", "--identities", "--angle", "--steps",
                                          "--open",  "--stretch", "--pack"};

static int parse_long(const char *opt, const char *text, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end || errno || v < lo || v > hi)
        return cli_usage_error("synth", "%s: '%s' is not an integer in [%ld, %ld]", opt, text,
                               lo, hi);
    *out = v;
    return CLI_OK;
}

static int parse_double(const char *opt, const char *text, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end || errno || !(v >= lo && v <= hi))
        return cli_usage_error("synth", "%s: '%s' is not a number in [%g, %g]", opt, text, lo,
                               hi);
    *out = v;
    return CLI_OK;
}

static int parse_expressions(const char *text, unsigned *mask)
{
    *mask = 0;
    char buf[256];
    if (strlen(text) >= sizeof buf)
        return cli_usage_error("synth", "--expressions: list too long");
    strcpy(buf, text);
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        int e = elsa_synth_expression_parse(t);
        if (e < 0)
            return cli_usage_error("synth",
                                   "--expressions: unknown expression '%s' (neutral, happy, "
                                   "angry)",
                                   t);
        *mask |= 1u << e;
    }
    if (!*mask)
        return cli_usage_error("synth", "--expressions: empty list");
    return CLI_OK;
}

/* 1 when path is a folder with nothing in it, 0 when it has entries, -1 when
 * it cannot be read. */
static int dir_empty(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return -1;
    struct dirent *e;
    int empty = 1;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
            empty = 0;
            break;
        }
    closedir(d);
    return empty;
}

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb, (void)flag, (void)ftw;
    return remove(path);
}

static void rm_tree(const char *path)
{
    nftw(path, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* elsa synth ict --model DIR --pack FILE. */
static int pack_model(const char *model, const char *pack, const char *out, int quiet)
{
    if (!model)
        return cli_usage_error("synth", "--pack needs --model DIR (the ICT-FaceKit folder)");
    if (out)
        return cli_usage_error("synth", "--pack writes one file and no meshes: drop -o");
    if (!cli_has_extension(pack, ".h5"))
        return cli_usage_error("synth", "--pack '%s': name it FILE.h5", pack);
    const char *outs[1] = {pack};
    int code = cli_check_outputs("synth", &model, 1, outs, 1);
    if (code)
        return code;
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("synth", CLI_IO, "out of memory");
    double t0 = cli_now();
    code = CLI_OK;
    if (elsa_synth_ict_pack(ctx, model, pack))
        code = cli_fail("synth", ctx);
    else if (!quiet) {
        struct stat sb;
        printf("packed %s into %s (%.1f MB) in %.2f s\n", model, pack,
               stat(pack, &sb) == 0 ? (double)sb.st_size / 1e6 : 0.0, cli_now() - t0);
    }
    elsa_context_free(&ctx);
    return code;
}

typedef struct synth_args {
    enum kind k;
    const char *out, *model, *pack; /* -o, --model, --pack (NULL when not given) */
    int quiet, force, format, open, have_vert;
    long seed, vertices, subjects, ids, steps;
    double angle, stretch;
    unsigned expr; /* --expressions as a bit mask */
    unsigned used; /* O_* bits of the kind-specific options given */
} synth_args;

static int parse_format(const char *text, int *format)
{
    if (!strcmp(text, "ply"))
        *format = ELSA_SYNTH_PLY;
    else if (!strcmp(text, "obj"))
        *format = ELSA_SYNTH_OBJ;
    else if (!strcmp(text, "off"))
        *format = ELSA_SYNTH_OFF;
    else
        return cli_usage_error("synth", "--format: '%s' is not ply, obj or off", text);
    return CLI_OK;
}

enum { OPT_SEED = 256, OPT_VERT, OPT_SUBJ, OPT_EXPR, OPT_MODEL, OPT_IDS, OPT_ANGLE,
       OPT_STEPS, OPT_OPEN, OPT_STRETCH, OPT_FORMAT, OPT_FORCE, OPT_PACK };

/* One option c with its argument text into a; -1 after --help. */
static int parse_option(int c, const char *text, synth_args *a)
{
    switch (c) {
    case 'o': a->out = text; return CLI_OK;
    case OPT_FORCE: a->force = 1; return CLI_OK;
    case 'q': a->quiet = 1; return CLI_OK;
    case 'h': fputs(*kinds[a->k].help, stdout); return -1;
    case OPT_FORMAT: return parse_format(text, &a->format);
    case OPT_SEED: a->used |= O_SEED; return parse_long("--seed", text, 0, LONG_MAX, &a->seed);
    case OPT_VERT:
        a->used |= O_VERT, a->have_vert = 1;
        return parse_long("--vertices", text, 12, a->k == K_FACES ? 200000 : 400000,
                          &a->vertices);
    case OPT_SUBJ:
        a->used |= O_SUBJ;
        return parse_long("--subjects", text, 1, 100000, &a->subjects);
    case OPT_EXPR: a->used |= O_EXPR; return parse_expressions(text, &a->expr);
    case OPT_MODEL: a->used |= O_MODEL, a->model = text; return CLI_OK;
    case OPT_PACK: a->used |= O_PACK, a->pack = text; return CLI_OK;
    case OPT_IDS: a->used |= O_IDS; return parse_long("--identities", text, 1, 1000, &a->ids);
    case OPT_ANGLE: a->used |= O_ANGLE; return parse_double("--angle", text, 0, 180, &a->angle);
    case OPT_STEPS: a->used |= O_STEPS; return parse_long("--steps", text, 2, 1000, &a->steps);
    case OPT_OPEN: a->used |= O_OPEN, a->open = 1; return CLI_OK;
    case OPT_STRETCH:
        a->used |= O_STRETCH;
        return parse_double("--stretch", text, 1e-6, 1e6, &a->stretch);
    default: return cli_unknown_option("synth");
    }
}

/* The kind in argv[1]; -1 after --help. */
static int parse_kind(int argc, char **argv, enum kind *k)
{
    if (argc < 2)
        return cli_usage_error("synth", "no kind given");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(synth_help, stdout);
        return -1;
    }
    *k = K_COUNT;
    for (int i = 0; i < K_COUNT; i++)
        if (!strcmp(argv[1], kinds[i].name))
            *k = (enum kind)i;
    if (*k == K_COUNT)
        return cli_usage_error("synth", "unknown kind '%s' (faces, ict, barbell, arm, bend, "
                               "torus-barrel, icosahedron)",
                               argv[1]);
    return CLI_OK;
}

/* The kind, its options, and which of them the kind takes; -1 after --help. */
static int parse(int argc, char **argv, synth_args *a)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},   {"force", no_argument, NULL, OPT_FORCE},
        {"seed", required_argument, NULL, OPT_SEED}, {"vertices", required_argument, NULL, OPT_VERT},
        {"subjects", required_argument, NULL, OPT_SUBJ},
        {"expressions", required_argument, NULL, OPT_EXPR},
        {"model", required_argument, NULL, OPT_MODEL},
        {"identities", required_argument, NULL, OPT_IDS},
        {"angle", required_argument, NULL, OPT_ANGLE},
        {"steps", required_argument, NULL, OPT_STEPS}, {"open", no_argument, NULL, OPT_OPEN},
        {"stretch", required_argument, NULL, OPT_STRETCH},
        {"pack", required_argument, NULL, OPT_PACK},
        {"format", required_argument, NULL, OPT_FORMAT}, {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},            {NULL, 0, NULL, 0}};
    int c, rc = parse_kind(argc, argv, &a->k);
    if (rc)
        return rc;
    optind = 1;
    argc--, argv++; /* argv[0] is now the kind */
    while ((c = cli_getopt(argc, argv, "o:qh", longopts)) != -1)
        if ((rc = parse_option(c, optarg, a)))
            return rc;
    if (optind < argc)
        return cli_usage_error("synth", "unexpected argument '%s'", argv[optind]);
    for (unsigned b = 0; b < sizeof option_name / sizeof *option_name; b++)
        if ((a->used & (1u << b)) && !(kinds[a->k].allowed & (1u << b)))
            return cli_usage_error("synth", "%s does not apply to kind '%s'", option_name[b],
                                   kinds[a->k].name);
    return CLI_OK;
}

/* The output folder: a->out without trailing slashes into dir (PATH_MAX);
 * *replace when it exists with entries (--force), checked against the model
 * read. */
static int check_output(const synth_args *a, char *dir, int *replace)
{
    if (!a->out || !*a->out)
        return cli_usage_error("synth", "no output folder (-o DIR)");
    if (strlen(a->out) >= PATH_MAX - 32)
        return cli_usage_error("synth", "output path too long");
    strcpy(dir, a->out);
    for (size_t n = strlen(dir); n > 1 && dir[n - 1] == '/'; n--)
        dir[n - 1] = '\0';
    struct stat sb;
    const int exists = stat(dir, &sb) == 0;
    if (exists && !S_ISDIR(sb.st_mode))
        return cli_usage_error("synth", "'%s' exists and is not a folder", dir);
    const int empty = exists ? dir_empty(dir) : 1;
    if (exists && empty < 0)
        return cli_error("synth", CLI_IO, "%s: cannot read: %s", dir, strerror(errno));
    if (exists && !empty && !a->force)
        return cli_usage_error("synth", "'%s' exists and is not empty (--force replaces it)",
                               dir);
    *replace = exists && !empty;
    /* the model folder (ict) against the folder written */
    char slashed[PATH_MAX + 2];
    snprintf(slashed, sizeof slashed, "%s/", dir);
    const char *in = a->k == K_ICT
                         ? (a->model ? a->model : elsa_synth_ict_options_default().model)
                         : NULL;
    const char *outs[1] = {slashed};
    return cli_check_outputs("synth", &in, 1, outs, 1);
}

static int generate(elsa_context *ctx, const synth_args *a, elsa_synth_set **set)
{
    if (a->k == K_FACES) {
        elsa_synth_faces_options o = elsa_synth_faces_options_default();
        o.seed = (uint64_t)a->seed;
        o.subjects = (int32_t)a->subjects;
        if (a->have_vert)
            o.vertices = (int32_t)a->vertices;
        o.expressions = a->expr;
        return elsa_synth_faces(ctx, &o, set);
    }
    if (a->k == K_ICT) {
        elsa_synth_ict_options o = elsa_synth_ict_options_default();
        o.seed = (uint64_t)a->seed;
        o.subjects = (int32_t)a->subjects;
        o.expressions = a->expr;
        o.identities = (int32_t)a->ids;
        if (a->model)
            o.model = a->model;
        return elsa_synth_ict(ctx, &o, set);
    }
    if (a->k == K_ICO)
        return elsa_synth_icosahedron(ctx, set);
    elsa_synth_shape_options o = elsa_synth_shape_options_default();
    o.seed = (uint64_t)a->seed;
    if (a->have_vert)
        o.vertices = (int32_t)a->vertices;
    o.angle = a->angle;
    o.steps = (int32_t)a->steps;
    o.open = a->open;
    o.stretch = a->stretch;
    switch (a->k) {
    case K_BARBELL: return elsa_synth_barbell(ctx, &o, set);
    case K_ARM: return elsa_synth_arm(ctx, &o, set);
    case K_BEND: return elsa_synth_bend(ctx, &o, set);
    default: return elsa_synth_torus_barrel(ctx, &o, set);
    }
}

/* The meshes and labels.csv of set into the folder tmp. */
static int write_set(elsa_context *ctx, const elsa_synth_set *set, const char *tmp, int format,
                     int quiet)
{
    cli_progress prog;
    cli_progress_start(&prog, "synth", set->n, quiet);
    int code = CLI_OK;
    for (int32_t i = 0; i < set->n && !code; i++) {
        if (elsa_synth_write_mesh(ctx, set, i, tmp, format))
            code = cli_fail("synth", ctx);
        cli_progress_step(&prog, i + 1);
    }
    cli_progress_end(&prog);
    if (!code && elsa_synth_write_labels(ctx, set, tmp))
        code = cli_fail("synth", ctx);
    return code;
}

/* Renames the written folder tmp to dir.  With replace, the old dir is moved
 * aside first, put back when the rename fails, and removed after. */
static int install_folder(const char *tmp, const char *dir, int replace)
{
    int code = CLI_OK;
    char old[PATH_MAX + 32] = "";
    if (replace) {
        snprintf(old, sizeof old, "%s.old-XXXXXX", dir);
        if (!mkdtemp(old) || rename(dir, old)) {
            code = cli_error("synth", CLI_IO, "cannot move '%s' aside: %s", dir, strerror(errno));
            if (old[0])
                rmdir(old);
            old[0] = '\0';
        }
    }
    if (!code && rename(tmp, dir)) {
        code = cli_error("synth", CLI_IO, "cannot rename '%s' to '%s': %s", tmp, dir,
                         strerror(errno));
        if (old[0])
            rename(old, dir); /* put the old folder back */
        old[0] = '\0';
    }
    if (old[0])
        rm_tree(old);
    return code;
}

/* A new folder beside dir (dir.tmp-XXXXXX, into tmp) with the permissions
 * mkdir would give. */
static int make_temporary_folder(const char *dir, char *tmp, size_t size)
{
    snprintf(tmp, size, "%s.tmp-XXXXXX", dir);
    if (!mkdtemp(tmp))
        return cli_error("synth", CLI_IO, "cannot create '%s': %s", tmp, strerror(errno));
    mode_t um = umask(0); /* mkdtemp makes 0700; let the umask decide */
    umask(um);
    chmod(tmp, 0777 & ~um);
    return CLI_OK;
}

/* Generates the set and writes it to dir: into a temporary folder, then
 * renamed, so dir is never half-written. */
static int synth_run(const synth_args *a, const char *dir, int replace)
{
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("synth", CLI_IO, "out of memory");
    elsa_synth_set *set = NULL;
    const double t0 = cli_now();
    char tmp[PATH_MAX + 32];
    int code = CLI_OK;
    if (generate(ctx, a, &set))
        code = cli_fail("synth", ctx);
    else if (!(code = make_temporary_folder(dir, tmp, sizeof tmp))) {
        code = write_set(ctx, set, tmp, a->format, a->quiet);
        if (!code)
            code = install_folder(tmp, dir, replace);
        if (code)
            rm_tree(tmp);
        else if (!a->quiet)
            printf("%s\nwrote %d %s files and labels.csv to %s in %.2f s\n", set->note, set->n,
                   elsa_synth_format_name(a->format), dir, cli_now() - t0);
    }
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
    return code;
}

int elsa_cmd_synth(int argc, char **argv)
{
    synth_args a = {.format = ELSA_SYNTH_PLY, .seed = 1, .subjects = 10, .steps = 2,
                    .angle = 90, .stretch = 4, .expr = 7u};
    int code = parse(argc, argv, &a);
    if (code)
        return code < 0 ? CLI_OK : code;
    if (a.pack)
        return pack_model(a.model, a.pack, a.out, a.quiet);
    char dir[PATH_MAX];
    int replace = 0;
    if ((code = check_output(&a, dir, &replace)))
        return code;
    return synth_run(&a, dir, replace);
}
