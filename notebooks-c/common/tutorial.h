/* notebooks-c: the few helpers every tutorial shares, so that each main.c
 * shows only its idea (libigl's tutorials share tutorial_shared_path.h the
 * same way).  Not part of libelsa: plain static functions over its API.
 *
 *   TRY(ctx, call)           every elsa call returns 0 or a negative status
 *                            with the reason in the context; print it, stop.
 *   tutorial_out_dir         the output folder: argv[1] or ".", created.
 *   tutorial_path            dir/name into a caller's buffer (one '/').
 *   tutorial_faces_store     synthetic faces (datasets-synthetic/synth.h)
 *                            straight into a new store, with their labels.
 *   tutorial_picture         a contact sheet to PNG, or a note when elsa was
 *                            built without rendering.
 */
#ifndef ELSA_TUTORIAL_H
#define ELSA_TUTORIAL_H

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "elsa.h"
#include "synth.h"

#define TRY(ctx, call)                                                                        \
    do {                                                                                      \
        if ((call) != ELSA_OK)                                                                \
            tutorial_fail((ctx), #call);                                                      \
    } while (0)

/* Prints the library's message for the failed call and exits with the
 * command-line exit code of its status (1 usage, 2 input, 3 numeric, 4 I/O). */
static inline void tutorial_fail(const elsa_context *ctx, const char *what)
{
    fprintf(stderr, "%s\n  failed: %s\n", what, elsa_context_message(ctx));
    exit(elsa_exit_code(elsa_context_status(ctx)));
}

/* A trailing '/' on dir is not doubled: "out/" and "out" both give out/name. */
static inline void tutorial_path(char *buf, size_t size, const char *dir, const char *name)
{
    size_t n = strlen(dir);
    const char *sep = n > 0 && dir[n - 1] == '/' ? "" : "/";
    if (snprintf(buf, size, "%s%s%s", dir, sep, name) >= (int)size) {
        fprintf(stderr, "path too long: %s%s%s\n", dir, sep, name);
        exit(1);
    }
}

static inline const char *tutorial_out_dir(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : ".";
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "%s: cannot create: %s\n", dir, strerror(errno));
        exit(4);
    }
    return dir;
}

/* Generates the faces of opts and writes them into a new store at path
 * (replacing it), one row per face named like the set (s0000_neutral, ...),
 * with every label of the set (subject, expression, intensity, width, ...).
 * Then opens the store read-only into *out.  The set is returned in *set
 * when set is non-NULL (it knows the true parameters), else freed. */
static inline int tutorial_faces_store(elsa_context *ctx, const elsa_synth_faces_options *opts,
                                       const char *path, elsa_store **out,
                                       elsa_synth_set **set)
{
    elsa_synth_set *fs = NULL;
    elsa_topology *t = NULL;
    elsa_store *s = NULL;
    double *X = NULL;
    elsa_store_options so = elsa_store_options_default();
    so.overwrite = 1;
    int rc = elsa_synth_faces(ctx, opts, &fs);
    if (!rc)
        rc = elsa_topology_alloc(ctx, fs->V, fs->F, fs->faces, &t);
    if (!rc)
        rc = elsa_store_create(ctx, path, t, &so, &s);
    if (!rc && !(X = elsa_malloc(ctx, 3 * (size_t)fs->V, sizeof(double))))
        rc = ELSA_ENOMEM;
    for (int32_t i = 0; !rc && i < fs->n; i++) {
        rc = elsa_synth_set_positions(ctx, fs, i, X);
        if (!rc)
            rc = elsa_store_append(ctx, s, fs->names[i], X, "elsa_synth_faces");
        for (int32_t k = 0; !rc && k < fs->n_keys; k++)
            rc = elsa_store_label_set(ctx, s, fs->keys[k], i, fs->values[i * fs->n_keys + k]);
    }
    if (!rc)
        rc = elsa_store_commit(ctx, &s); /* frees s */
    if (!rc)
        rc = elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, out);
    elsa_store_close(&s);
    elsa_free(X);
    elsa_topology_free(&t);
    if (!rc && set)
        *set = fs;
    else
        elsa_synth_set_free(&fs);
    return rc;
}

/* Renders the items with opts into path.  Without rendering (meson
 * -Drender=disabled, or no OSMesa) prints a note and succeeds. */
static inline int tutorial_picture(elsa_context *ctx, const char *path,
                                   const elsa_render_item *items, int32_t n,
                                   const elsa_render_options *opts)
{
    if (!elsa_render_available()) {
        printf("(elsa was built without rendering: no %s)\n", path);
        return ELSA_OK;
    }
    elsa_render_image *img = NULL;
    int rc = elsa_render_sheet(ctx, items, n, opts, &img);
    if (!rc)
        rc = elsa_render_png_write(ctx, path, img);
    if (!rc)
        printf("wrote %s (%d x %d)\n", path, img->width, img->height);
    elsa_render_image_free(&img);
    return rc;
}

#endif
