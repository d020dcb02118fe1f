/* elsa store: a mesh reader that parses files ahead in a background thread,
 * so that an import overlaps parsing with compressing and writing. */
#include "store/store.h"

#include <pthread.h>
#include <stdio.h>
#include <string.h>

typedef struct reader_slot {
    elsa_mesh *mesh;
    elsa_mesh_file_read_info info;
    int status;
    char message[1024];
} reader_slot;

struct elsa_store_reader {
    char **paths;
    int64_t n;
    elsa_mesh_file_read_options opts;
    int depth;
    reader_slot *ring;    /* depth slots */
    int64_t head, tail;   /* next to hand out, next to fill (ring indices mod depth) */
    int stop, done, started;
    pthread_mutex_t lock;
    pthread_cond_t changed;
    pthread_t thread;
};

static void *reader_main(void *arg)
{
    elsa_store_reader *r = arg;
    elsa_context *ctx = elsa_context_alloc();
    for (int64_t i = 0; i < r->n; i++) {
        pthread_mutex_lock(&r->lock);
        while (!r->stop && r->tail - r->head >= r->depth)
            pthread_cond_wait(&r->changed, &r->lock);
        int stop = r->stop;
        pthread_mutex_unlock(&r->lock);
        if (stop)
            break;
        reader_slot slot;
        memset(&slot, 0, sizeof slot);
        if (!ctx)
            slot.status = ELSA_ENOMEM;
        else {
            elsa_context_clear(ctx);
            slot.status = elsa_mesh_read(ctx, r->paths[i], &r->opts, &slot.mesh, &slot.info);
            if (slot.status)
                snprintf(slot.message, sizeof slot.message, "%s", elsa_context_message(ctx));
        }
        if (slot.status && !slot.message[0])
            snprintf(slot.message, sizeof slot.message, "%s: cannot read (%s)", r->paths[i],
                     elsa_status_name(slot.status));
        pthread_mutex_lock(&r->lock);
        r->ring[r->tail % r->depth] = slot;
        r->tail++;
        pthread_cond_broadcast(&r->changed);
        pthread_mutex_unlock(&r->lock);
        if (slot.status)
            break; /* the consumer stops at the first error */
    }
    pthread_mutex_lock(&r->lock);
    r->done = 1;
    pthread_cond_broadcast(&r->changed);
    pthread_mutex_unlock(&r->lock);
    elsa_context_free(&ctx);
    return NULL;
}

void elsa_store_reader_free(elsa_store_reader **pr)
{
    if (!pr || !*pr)
        return;
    elsa_store_reader *r = *pr;
    if (r->started) {
        pthread_mutex_lock(&r->lock);
        r->stop = 1;
        pthread_cond_broadcast(&r->changed);
        pthread_mutex_unlock(&r->lock);
        pthread_join(r->thread, NULL);
    }
    if (r->ring)
        for (int64_t i = r->head; i < r->tail; i++)
            elsa_mesh_free(&r->ring[i % r->depth].mesh);
    for (int64_t i = 0; r->paths && i < r->n; i++)
        elsa_free(r->paths[i]);
    elsa_free(r->paths);
    elsa_free(r->ring);
    pthread_mutex_destroy(&r->lock);
    pthread_cond_destroy(&r->changed);
    elsa_free(r);
    *pr = NULL;
}

int elsa_store_reader_alloc(elsa_context *ctx, const char *const *paths, int64_t n,
                            const elsa_mesh_file_read_options *opts, int depth,
                            elsa_store_reader **out)
{
    if (n < 0 || (n > 0 && !paths))
        return elsa_error(ctx, ELSA_EUSAGE, "elsa_store_reader_alloc: no paths");
    if (depth < 1)
        depth = 2;
    elsa_store_reader *r = elsa_malloc(ctx, 1, sizeof *r);
    if (!r)
        return ELSA_ENOMEM;
    pthread_mutex_init(&r->lock, NULL);
    pthread_cond_init(&r->changed, NULL);
    r->n = n;
    r->depth = depth;
    r->opts = opts ? *opts : elsa_mesh_file_read_options_default();
    r->paths = elsa_malloc(ctx, (size_t)n, sizeof *r->paths);
    r->ring = elsa_malloc(ctx, (size_t)depth, sizeof *r->ring);
    int rc = r->paths && r->ring ? ELSA_OK : ELSA_ENOMEM;
    for (int64_t i = 0; i < n && !rc; i++) {
        size_t len = strlen(paths[i]) + 1;
        r->paths[i] = elsa_malloc(ctx, len, 1);
        if (!r->paths[i])
            rc = ELSA_ENOMEM;
        else
            memcpy(r->paths[i], paths[i], len);
    }
    if (!rc && pthread_create(&r->thread, NULL, reader_main, r) != 0)
        rc = elsa_error(ctx, ELSA_ENOMEM, "cannot start the reader thread");
    else if (!rc)
        r->started = 1;
    if (rc) {
        elsa_store_reader_free(&r);
        return rc;
    }
    *out = r;
    return ELSA_OK;
}

int elsa_store_reader_next(elsa_context *ctx, elsa_store_reader *r, elsa_mesh **mesh,
                           elsa_mesh_file_read_info *info)
{
    *mesh = NULL;
    pthread_mutex_lock(&r->lock);
    while (r->head == r->tail && !r->done)
        pthread_cond_wait(&r->changed, &r->lock);
    if (r->head == r->tail) { /* done */
        pthread_mutex_unlock(&r->lock);
        return ELSA_OK;
    }
    reader_slot slot = r->ring[r->head % r->depth];
    r->ring[r->head % r->depth].mesh = NULL;
    r->head++;
    pthread_cond_broadcast(&r->changed);
    pthread_mutex_unlock(&r->lock);
    if (slot.status)
        return elsa_error(ctx, slot.status, "%s", slot.message);
    *mesh = slot.mesh;
    if (info)
        *info = slot.info;
    return ELSA_OK;
}
