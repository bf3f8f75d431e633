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

#include <stdatomic.h>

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

/* A phase's pieces 0 .. count - 1, handed out to the threads in turn:
 * from the front by cvt_pieces_next, or from both ends by
 * cvt_pieces_next_end (the caller's thread taking the front, the others
 * the back); both answer count when none is left or a thread has failed
 * (cvt_pieces_fail: the first failure is kept, with an internal error's
 * place).  The counters each have a cache line of their own. */
typedef struct cvt_pieces {
    size_t count;
    cvt_status st;   /* the first failure */
    char why[256];   /* its place, when it is CVT_ERR_INTERNAL */
    _Alignas(64) atomic_size_t next;
    _Alignas(64) _Atomic uint64_t ends; /* the next front piece, high half; the back end, low */
    _Alignas(64) atomic_int failed;
} cvt_pieces;

/* log2 of the size of the pieces n items are cut into: 256 pieces or
 * more, of 2^8 to 2^12 items (only n decides, never the threads). */
int cvt_pieces_shift(size_t n);

size_t cvt_pieces_next(cvt_pieces *P);
size_t cvt_pieces_next_end(cvt_pieces *P, int front);
void cvt_pieces_fail(cvt_pieces *P, cvt_status st);

/* Runs a phase of count pieces (at most 2^32): fn(arg, w) on every thread
 * of the pool, P reset first (a failure of an earlier phase included);
 * the first failure's status, an internal error's place carried to the
 * calling thread (cvt_internal_error_text). */
cvt_status cvt_pool_run_pieces(cvt_pool *p, cvt_pieces *P, size_t count, cvt_pool_fn fn,
                               void *arg);

#endif
