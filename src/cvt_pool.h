/* cvt_pool: a fixed set of worker threads that run one job at a time, for
 * the phases of an iteration that split into independent pieces (the
 * L-inf cells).  A job is a function called once on every thread,
 * fn(arg, w) for w = 0 .. threads - 1, w = 0 on the caller's thread; run
 * returns when every call has.  The job splits its work by w (or hands
 * pieces out itself), so what it computes never depends on which thread
 * took which piece when it is written to be so (cvt_cells is).
 *
 * Ownership: cvt_pool_new allocates the pool and starts its threads (the
 * only allocation); cvt_pool_delete stops and joins them and frees it.
 * One thread at a time may call cvt_pool_run on a pool; nothing else in
 * the library is touched by the pool's threads but what the job reads and
 * writes.
 */
#ifndef CVT_POOL_H
#define CVT_POOL_H

#include "cvt_base.h"

typedef struct cvt_pool cvt_pool;
typedef void (*cvt_pool_fn)(void *arg, int worker);

/* The largest pool: more threads than this are refused. */
enum { CVT_POOL_MAX = 64 };

/* The number of processors online (at least 1). */
int cvt_pool_cpus(void);

/* A pool of `threads` (1 .. CVT_POOL_MAX; 1 starts no thread).  Errors:
 * CVT_ERR_INPUT (threads out of range), CVT_ERR_NOMEM (no memory, or the
 * system refused a thread). */
cvt_status cvt_pool_new(int threads, const cvt_allocator *a, cvt_pool **out);
void cvt_pool_delete(cvt_pool *p);
int cvt_pool_threads(const cvt_pool *p);

/* Calls fn(arg, w) on every thread of the pool at once and waits for all. */
void cvt_pool_run(cvt_pool *p, cvt_pool_fn fn, void *arg);

#endif
