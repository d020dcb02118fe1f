/* elsa stats: a pass over the column stripes of the data on two workers. */
#include "stats/stats_internal.h"

#include "linalg/blas_threads_internal.h"

#include <cblas.h>
#include <pthread.h>

/* Both cores work on every stripe, each on its own part of every stage:
 * the rows of its half are read (copying out of the page cache: system
 * calls and memory traffic; what is done to each row is done as it
 * arrives), then, where a job needs it, the columns of its half are worked
 * on, then its half of the BLAS work runs, single-threaded.  The other
 * arrangements are slower: one reader thread ahead of two-threaded BLAS
 * leaves OpenBLAS's idle workers spinning in sched_yield against the
 * reader, and two-threaded BLAS after a serial read leaves a core idle
 * while reading.  A barrier after each stage separates the stages. */
typedef struct pass_state {
    const stats_stripe_job *job;
    double *S;
    pthread_barrier_t barrier;
    int threaded;
    int rc[2];
    elsa_context *ctx[2];
} pass_state;

static void pass_wait(pass_state *p)
{
    if (p->threaded)
        pthread_barrier_wait(&p->barrier);
}

/* Worker t: rows [t ? h : 0, t ? n : h), columns likewise of each stripe. */
static void pass_worker(pass_state *p, int t)
{
    const stats_stripe_job *j = p->job;
    const int64_t h = j->n / 2;
    for (int32_t c0 = 0; c0 < j->E; c0 += j->w) {
        const int32_t wc = j->E - c0 < j->w ? j->E - c0 : j->w, hw = wc / 2;
        const int64_t r0 = t ? h : 0, r1 = t ? j->n : h;
        if (r1 > r0 && !p->rc[t])
            p->rc[t] = j->fill(p->ctx[t], j->arg, t, r0, r1 - r0, c0, wc, p->S + r0 * wc);
        pass_wait(p);
        if (p->rc[0] || p->rc[1])
            return; /* both see both statuses after the barrier: both stop */
        if (j->columns) {
            j->columns(j->arg, c0, wc, t ? hw : 0, t ? wc - hw : hw, p->S);
            pass_wait(p);
        }
        j->use(j->arg, t, c0, wc, p->S);
        pass_wait(p);
    }
}

static void *pass_thread(void *p_)
{
    pass_worker(p_, 1);
    return NULL;
}

/* Both workers on the calling thread, one stage after the other. */
static void pass_serial(pass_state *p)
{
    const stats_stripe_job *j = p->job;
    for (int32_t c0 = 0; c0 < j->E && !p->rc[0]; c0 += j->w) {
        const int32_t wc = j->E - c0 < j->w ? j->E - c0 : j->w;
        p->rc[0] = j->fill(p->ctx[0], j->arg, 0, 0, j->n, c0, wc, p->S);
        if (p->rc[0])
            break;
        if (j->columns)
            j->columns(j->arg, c0, wc, 0, wc, p->S);
        j->use(j->arg, 0, c0, wc, p->S);
        j->use(j->arg, 1, c0, wc, p->S);
    }
}

int stats_stripe_pass(elsa_context *ctx, const stats_stripe_job *job)
{
    pass_state p = {.job = job};
    p.S = job->S ? job->S : elsa_malloc_large(ctx, (size_t)(job->n * job->w), sizeof(double));
    if (!p.S)
        return ELSA_ENOMEM;
    p.ctx[0] = ctx;
    p.ctx[1] = job->n > 1 ? elsa_context_alloc() : NULL;
    pthread_t other;
    p.threaded = p.ctx[1] && pthread_barrier_init(&p.barrier, NULL, 2) == 0;
    if (p.threaded && pthread_create(&other, NULL, pass_thread, &p) != 0) {
        pthread_barrier_destroy(&p.barrier);
        p.threaded = 0;
    }
    if (p.threaded) {
        const int blas = elsa_blas_threads();
        elsa_blas_threads_set(1); /* the two workers are the threads */
        pass_worker(&p, 0);
        pthread_join(other, NULL);
        pthread_barrier_destroy(&p.barrier);
        elsa_blas_threads_set(blas);
    } else {
        pass_serial(&p);
    }
    /* the first rows' error first: worker 0 reads the first half */
    int rc = p.rc[0] ? p.rc[0] : p.rc[1];
    if (!p.rc[0] && p.rc[1])
        elsa_error(ctx, rc, "%s", elsa_context_message(p.ctx[1]));
    elsa_context_free(&p.ctx[1]);
    if (!job->S)
        elsa_free(p.S);
    return rc;
}

void stats_gram_part(int part, int64_t n, int32_t w, const double *S, double *G)
{
    /* rows split at h: part 0 the (h x h) block of the first half and the
     * left half of the (n - h) x h block below it, part 1 the rest */
    const int64_t h = n / 2, q = h / 2;
    const int64_t a = part ? h : 0, m = part ? n - h : h;  /* the diagonal block */
    const int64_t b = part ? q : 0, k = part ? h - q : q;  /* columns of the block below */
    if (m > 0)
        cblas_dsyrk(CblasRowMajor, CblasLower, CblasNoTrans, (int)m, w, 1.0, S + a * w, w, 1.0,
                    G + a * n + a, (int)n);
    if (n - h > 0 && k > 0)
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)(n - h), (int)k, w, 1.0,
                    S + h * w, w, S + b * w, w, 1.0, G + h * n + b, (int)n);
}
