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

static int generate(elsa_context *ctx, enum kind k, uint64_t seed, long vertices, int have_vert,
                    long subjects, unsigned expr, const char *model, long ids, double angle,
                    long steps, int open, double stretch, elsa_synth_set **set)
{
    if (k == K_FACES) {
        elsa_synth_faces_options o = elsa_synth_faces_options_default();
        o.seed = seed;
        o.subjects = (int32_t)subjects;
        if (have_vert)
            o.vertices = (int32_t)vertices;
        o.expressions = expr;
        return elsa_synth_faces(ctx, &o, set);
    }
    if (k == K_ICT) {
        elsa_synth_ict_options o = elsa_synth_ict_options_default();
        o.seed = seed;
        o.subjects = (int32_t)subjects;
        o.expressions = expr;
        o.identities = (int32_t)ids;
        if (model)
            o.model = model;
        return elsa_synth_ict(ctx, &o, set);
    }
    if (k == K_ICO)
        return elsa_synth_icosahedron(ctx, set);
    elsa_synth_shape_options o = elsa_synth_shape_options_default();
    o.seed = seed;
    if (have_vert)
        o.vertices = (int32_t)vertices;
    o.angle = angle;
    o.steps = (int32_t)steps;
    o.open = open;
    o.stretch = stretch;
    switch (k) {
    case K_BARBELL: return elsa_synth_barbell(ctx, &o, set);
    case K_ARM: return elsa_synth_arm(ctx, &o, set);
    case K_BEND: return elsa_synth_bend(ctx, &o, set);
    default: return elsa_synth_torus_barrel(ctx, &o, set);
    }
}

int elsa_cmd_synth(int argc, char **argv)
{
    if (argc < 2)
        return cli_usage_error("synth", "no kind given");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(synth_help, stdout);
        return CLI_OK;
    }
    enum kind k = K_COUNT;
    for (int i = 0; i < K_COUNT; i++)
        if (!strcmp(argv[1], kinds[i].name))
            k = (enum kind)i;
    if (k == K_COUNT)
        return cli_usage_error("synth", "unknown kind '%s' (faces, ict, barbell, arm, bend, "
                               "torus-barrel, icosahedron)",
                               argv[1]);
    enum { OPT_SEED = 256, OPT_VERT, OPT_SUBJ, OPT_EXPR, OPT_MODEL, OPT_IDS, OPT_ANGLE,
           OPT_STEPS, OPT_OPEN, OPT_STRETCH, OPT_FORMAT, OPT_FORCE, OPT_PACK };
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
    const char *out = NULL, *model = NULL, *pack = NULL;
    int quiet = 0, force = 0, format = ELSA_SYNTH_PLY, open = 0, have_vert = 0, c, rc;
    long seed = 1, vertices = 0, subjects = 10, ids = 0, steps = 2;
    double angle = 90, stretch = 4;
    unsigned expr = 7u, used = 0;
    optind = 1;
    argc--, argv++; /* argv[0] is now the kind */
    while ((c = cli_getopt(argc, argv, "o:qh", longopts)) != -1) {
        rc = CLI_OK;
        switch (c) {
        case 'o': out = optarg; break;
        case OPT_FORCE: force = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(*kinds[k].help, stdout); return CLI_OK;
        case OPT_FORMAT:
            if (!strcmp(optarg, "ply"))
                format = ELSA_SYNTH_PLY;
            else if (!strcmp(optarg, "obj"))
                format = ELSA_SYNTH_OBJ;
            else if (!strcmp(optarg, "off"))
                format = ELSA_SYNTH_OFF;
            else
                return cli_usage_error("synth", "--format: '%s' is not ply, obj or off", optarg);
            break;
        case OPT_SEED:
            used |= O_SEED;
            rc = parse_long("--seed", optarg, 0, LONG_MAX, &seed);
            break;
        case OPT_VERT:
            used |= O_VERT, have_vert = 1;
            rc = parse_long("--vertices", optarg, 12, k == K_FACES ? 200000 : 400000, &vertices);
            break;
        case OPT_SUBJ:
            used |= O_SUBJ;
            rc = parse_long("--subjects", optarg, 1, 100000, &subjects);
            break;
        case OPT_EXPR:
            used |= O_EXPR;
            rc = parse_expressions(optarg, &expr);
            break;
        case OPT_MODEL: used |= O_MODEL, model = optarg; break;
        case OPT_PACK: used |= O_PACK, pack = optarg; break;
        case OPT_IDS:
            used |= O_IDS;
            rc = parse_long("--identities", optarg, 1, 1000, &ids);
            break;
        case OPT_ANGLE:
            used |= O_ANGLE;
            rc = parse_double("--angle", optarg, 0, 180, &angle);
            break;
        case OPT_STEPS:
            used |= O_STEPS;
            rc = parse_long("--steps", optarg, 2, 1000, &steps);
            break;
        case OPT_OPEN: used |= O_OPEN, open = 1; break;
        case OPT_STRETCH:
            used |= O_STRETCH;
            rc = parse_double("--stretch", optarg, 1e-6, 1e6, &stretch);
            break;
        default: return cli_unknown_option("synth");
        }
        if (rc)
            return rc;
    }
    if (optind < argc)
        return cli_usage_error("synth", "unexpected argument '%s'", argv[optind]);
    for (unsigned b = 0; b < sizeof option_name / sizeof *option_name; b++)
        if ((used & (1u << b)) && !(kinds[k].allowed & (1u << b)))
            return cli_usage_error("synth", "%s does not apply to kind '%s'", option_name[b],
                                   kinds[k].name);
    if (pack)
        return pack_model(model, pack, out, quiet);
    if (!out || !*out)
        return cli_usage_error("synth", "no output folder (-o DIR)");
    /* DIR without trailing slashes */
    char dir[PATH_MAX];
    if (strlen(out) >= sizeof dir - 32)
        return cli_usage_error("synth", "output path too long");
    strcpy(dir, out);
    for (size_t n = strlen(dir); n > 1 && dir[n - 1] == '/'; n--)
        dir[n - 1] = '\0';
    struct stat sb;
    int exists = stat(dir, &sb) == 0;
    if (exists && !S_ISDIR(sb.st_mode))
        return cli_usage_error("synth", "'%s' exists and is not a folder", dir);
    int empty = exists ? dir_empty(dir) : 1;
    if (exists && empty < 0)
        return cli_error("synth", CLI_IO, "%s: cannot read: %s", dir, strerror(errno));
    if (exists && !empty && !force)
        return cli_usage_error("synth", "'%s' exists and is not empty (--force replaces it)",
                               dir);

    { /* the model folder (ict) against the folder written */
        char slashed[PATH_MAX + 2];
        snprintf(slashed, sizeof slashed, "%s/", dir);
        const char *in = k == K_ICT ? (model ? model : elsa_synth_ict_options_default().model)
                                    : NULL;
        const char *outs[1] = {slashed};
        int checked = cli_check_outputs("synth", &in, 1, outs, 1);
        if (checked)
            return checked;
    }
    elsa_context *ctx = elsa_context_alloc();
    if (!ctx)
        return cli_error("synth", CLI_IO, "out of memory");
    elsa_synth_set *set = NULL;
    double t0 = cli_now();
    if (generate(ctx, k, (uint64_t)seed, vertices, have_vert, subjects, expr, model, ids, angle,
                 steps, open, stretch, &set)) {
        int code = cli_fail("synth", ctx);
        elsa_context_free(&ctx);
        return code;
    }
    char tmp[PATH_MAX + 32];
    snprintf(tmp, sizeof tmp, "%s.tmp-XXXXXX", dir);
    if (!mkdtemp(tmp)) {
        int code = cli_error("synth", CLI_IO, "cannot create '%s': %s", tmp, strerror(errno));
        elsa_synth_set_free(&set);
        elsa_context_free(&ctx);
        return code;
    }
    { /* mkdtemp makes 0700; let the umask decide, as mkdir would */
        mode_t um = umask(0);
        umask(um);
        chmod(tmp, 0777 & ~um);
    }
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
    if (!code) {
        char old[PATH_MAX + 32] = "";
        if (exists && !empty) { /* --force: move the old folder aside first */
            snprintf(old, sizeof old, "%s.old-XXXXXX", dir);
            if (!mkdtemp(old) || rename(dir, old)) {
                code = cli_error("synth", CLI_IO, "cannot move '%s' aside: %s", dir,
                                 strerror(errno));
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
    }
    if (code)
        rm_tree(tmp);
    else if (!quiet)
        printf("%s\nwrote %d %s files and labels.csv to %s in %.2f s\n", set->note, set->n,
               elsa_synth_format_name(format), dir, cli_now() - t0);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
    return code;
}
