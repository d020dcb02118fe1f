/* elsa stats: a pass over the column stripes of the data, read ahead on a
 * thread of its own. */
#include "stats/stats_internal.h"

#include <pthread.h>
#include <stdio.h>

/* Two stripe buffers: the reader prepares stripe s (read, verify, check,
 * centre) into buffer s % 2 once stripe s - 2 was consumed, while the
 * caller's thread consumes the other (BLAS).  Reading is copying out of the
 * page cache, memory- and system-call-bound: it overlaps the dsyrk and the
 * dgemm.  (A second reader on alternate stripes gained nothing.) */
typedef struct pipe_state {
    stats_stripe_fill prepare;
    void *arg;
    elsa_context *reader_ctx; /* the reader raises errors here, not in the caller's */
    int32_t E, w, nstripes;
    double *buf[2];
    int32_t filled;   /* stripes prepared so far */
    int32_t consumed; /* stripes consumed so far */
    int rc;           /* the reader's error; it stops at the first */
    int stop;         /* the consumer is done: the reader stops */
    pthread_mutex_t lock;
    pthread_cond_t changed;
} pipe_state;

static void *pipe_reader(void *p_)
{
    pipe_state *p = p_;
    for (int32_t s = 0; s < p->nstripes; s++) {
        pthread_mutex_lock(&p->lock);
        while (s - p->consumed >= 2 && !p->stop)
            pthread_cond_wait(&p->changed, &p->lock);
        int stop = p->stop;
        pthread_mutex_unlock(&p->lock);
        if (stop)
            break;
        int32_t c0 = s * p->w, wc = p->E - c0 < p->w ? p->E - c0 : p->w;
        int rc = p->prepare(p->reader_ctx, p->arg, c0, wc, p->buf[s % 2]);
        pthread_mutex_lock(&p->lock);
        if (rc)
            p->rc = rc;
        else
            p->filled = s + 1;
        pthread_cond_broadcast(&p->changed);
        pthread_mutex_unlock(&p->lock);
        if (rc)
            break;
    }
    return NULL;
}

/* Waits for stripe s; the reader's error (moved to ctx) when it failed. */
static int pipe_take(elsa_context *ctx, pipe_state *p, int32_t s)
{
    pthread_mutex_lock(&p->lock);
    while (p->filled <= s && !p->rc)
        pthread_cond_wait(&p->changed, &p->lock);
    int rc = p->filled > s ? ELSA_OK : p->rc;
    pthread_mutex_unlock(&p->lock);
    return rc ? elsa_error(ctx, rc, "%s", elsa_context_message(p->reader_ctx)) : ELSA_OK;
}

static void pipe_release(pipe_state *p, int32_t consumed, int stop)
{
    pthread_mutex_lock(&p->lock);
    p->consumed = consumed;
    p->stop = stop;
    pthread_cond_broadcast(&p->changed);
    pthread_mutex_unlock(&p->lock);
}

int stats_stripe_pass(elsa_context *ctx, int64_t n, int32_t E, int32_t w,
                      stats_stripe_fill prepare, stats_stripe_use consume, void *arg)
{
    pipe_state p = {.prepare = prepare, .arg = arg, .E = E, .w = w};
    p.nstripes = (int32_t)((E + (int64_t)w - 1) / w);
    p.buf[0] = elsa_malloc(ctx, (size_t)(n * w), sizeof(double));
    p.buf[1] = p.nstripes > 1 ? elsa_malloc(ctx, (size_t)(n * w), sizeof(double)) : NULL;
    int rc = p.buf[0] && (p.buf[1] || p.nstripes < 2) ? ELSA_OK : ELSA_ENOMEM;
    pthread_t reader;
    int threaded = 0;
    if (!rc && p.nstripes > 1 && (p.reader_ctx = elsa_context_alloc())) {
        pthread_mutex_init(&p.lock, NULL);
        pthread_cond_init(&p.changed, NULL);
        threaded = pthread_create(&reader, NULL, pipe_reader, &p) == 0;
        if (!threaded) {
            pthread_mutex_destroy(&p.lock);
            pthread_cond_destroy(&p.changed);
        }
    }
    for (int32_t s = 0; s < p.nstripes && !rc; s++) {
        int32_t c0 = s * w, wc = E - c0 < w ? E - c0 : w;
        double *S = p.buf[threaded ? s % 2 : 0];
        rc = threaded ? pipe_take(ctx, &p, s) : prepare(ctx, arg, c0, wc, S);
        if (!rc)
            consume(arg, c0, wc, S);
        if (threaded && !rc)
            pipe_release(&p, s + 1, 0);
    }
    if (threaded) {
        pipe_release(&p, p.nstripes, 1);
        pthread_join(reader, NULL);
        pthread_mutex_destroy(&p.lock);
        pthread_cond_destroy(&p.changed);
    }
    elsa_context_free(&p.reader_ctx);
    elsa_free(p.buf[0]);
    elsa_free(p.buf[1]);
    return rc;
}
