/* cvt_pool: see cvt_pool.h.  One mutex and two condition variables: a job
 * is published by bumping a generation number, which every worker waits
 * on; the last worker to finish wakes the caller. */
#define _POSIX_C_SOURCE 200809L
#include "cvt_pool.h"

#include <pthread.h>
#include <string.h>
#include <unistd.h>

struct cvt_pool {
    const cvt_allocator *alloc;
    int threads;
    int started;         /* workers running (threads - 1 once made) */
    pthread_t *th;
    pthread_mutex_t mu;
    pthread_cond_t go;   /* a new job, or quit */
    pthread_cond_t done; /* the last worker finished the job */
    unsigned long gen;   /* jobs published so far */
    int pending;         /* workers still in the current job */
    int quit;
    cvt_pool_fn fn;
    void *arg;
};

typedef struct start_arg {
    cvt_pool *p;
    int w;
} start_arg;

static void *worker_main(void *v)
{
    cvt_pool *p = ((start_arg *)v)->p;
    const int w = ((start_arg *)v)->w;
    pthread_mutex_lock(&p->mu);
    unsigned long seen = p->gen;
    /* the start argument is read; the creator may reuse it */
    p->pending--;
    if (p->pending == 0) pthread_cond_signal(&p->done);
    for (;;) {
        while (p->gen == seen && !p->quit) pthread_cond_wait(&p->go, &p->mu);
        if (p->quit) break;
        seen = p->gen;
        cvt_pool_fn fn = p->fn;
        void *arg = p->arg;
        pthread_mutex_unlock(&p->mu);
        fn(arg, w);
        pthread_mutex_lock(&p->mu);
        if (--p->pending == 0) pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

int cvt_pool_cpus(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > CVT_POOL_MAX ? CVT_POOL_MAX : (int)n;
}

static void stop(cvt_pool *p)
{
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    for (int k = 0; k < p->started; k++) pthread_join(p->th[k], NULL);
    p->started = 0;
}

cvt_status cvt_pool_new(int threads, const cvt_allocator *a, cvt_pool **out)
{
    *out = NULL;
    if (threads < 1 || threads > CVT_POOL_MAX) return CVT_ERR_INPUT;
    cvt_pool *p = cvt_alloc(a, sizeof *p);
    if (!p) return CVT_ERR_NOMEM;
    *p = (cvt_pool){.alloc = a, .threads = threads};
    p->th = cvt_alloc(a, (size_t)threads * sizeof *p->th);
    if (!p->th) {
        cvt_free(a, p);
        return CVT_ERR_NOMEM;
    }
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    /* each worker reads its start argument, then says so (pending) */
    start_arg sa[CVT_POOL_MAX];
    pthread_mutex_lock(&p->mu);
    p->pending = threads - 1;
    pthread_mutex_unlock(&p->mu);
    for (int k = 1; k < threads; k++) {
        sa[k] = (start_arg){p, k};
        if (pthread_create(&p->th[p->started], NULL, worker_main, &sa[k]) != 0) break;
        p->started++;
    }
    pthread_mutex_lock(&p->mu);
    p->pending -= threads - 1 - p->started; /* those never made */
    while (p->pending > 0) pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
    if (p->started != threads - 1) {
        cvt_pool_delete(p);
        return CVT_ERR_NOMEM;
    }
    *out = p;
    return CVT_OK;
}

void cvt_pool_delete(cvt_pool *p)
{
    if (!p) return;
    stop(p);
    pthread_cond_destroy(&p->done);
    pthread_cond_destroy(&p->go);
    pthread_mutex_destroy(&p->mu);
    const cvt_allocator *a = p->alloc;
    cvt_free(a, p->th);
    cvt_free(a, p);
}

int cvt_pool_threads(const cvt_pool *p) { return p ? p->threads : 1; }

void cvt_pool_run(cvt_pool *p, cvt_pool_fn fn, void *arg)
{
    if (!p || p->threads == 1) {
        fn(arg, 0);
        return;
    }
    pthread_mutex_lock(&p->mu);
    p->fn = fn, p->arg = arg;
    p->pending = p->threads - 1;
    p->gen++;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    fn(arg, 0);
    pthread_mutex_lock(&p->mu);
    while (p->pending > 0) pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
}

int cvt_pieces_shift(size_t n)
{
    int k = 8;
    while (k < 12 && ((size_t)256 << k) < n) k++;
    return k;
}

size_t cvt_pieces_next(cvt_pieces *P)
{
    if (atomic_load_explicit(&P->failed, memory_order_relaxed)) return P->count;
    size_t k = atomic_fetch_add_explicit(&P->next, 1, memory_order_relaxed);
    return k < P->count ? k : P->count;
}

size_t cvt_pieces_next_end(cvt_pieces *P, int front)
{
    if (atomic_load_explicit(&P->failed, memory_order_relaxed)) return P->count;
    uint64_t v = atomic_load_explicit(&P->ends, memory_order_relaxed);
    for (;;) {
        uint64_t f = v >> 32, b = v & 0xffffffffu;
        if (f >= b) return P->count;
        uint64_t nv = front ? ((f + 1) << 32) | b : (f << 32) | (b - 1);
        if (atomic_compare_exchange_weak_explicit(&P->ends, &v, nv, memory_order_relaxed,
                                                  memory_order_relaxed))
            return (size_t)(front ? f : b - 1);
    }
}

void cvt_pieces_fail(cvt_pieces *P, cvt_status st)
{
    if (atomic_exchange(&P->failed, 1)) return;
    P->st = st;
    if (st == CVT_ERR_INTERNAL) {
        const char *m = cvt_last_internal_error();
        size_t l = strlen(m);
        l = l < sizeof P->why - 1 ? l : sizeof P->why - 1;
        memcpy(P->why, m, l), P->why[l] = 0;
    }
}

cvt_status cvt_pool_run_pieces(cvt_pool *p, cvt_pieces *P, size_t count, cvt_pool_fn fn,
                               void *arg)
{
    P->count = count, P->st = CVT_OK, P->why[0] = 0;
    atomic_store(&P->next, 0);
    atomic_store(&P->ends, (uint64_t)count);
    atomic_store(&P->failed, 0);
    cvt_pool_run(p, fn, arg);
    if (!atomic_load(&P->failed)) return CVT_OK;
    return P->st == CVT_ERR_INTERNAL ? cvt_internal_error_text(P->why) : P->st;
}
