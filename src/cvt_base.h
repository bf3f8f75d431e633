/* cvt_base: status codes, the index type, assertions, allocator hooks and
 * growable arrays.  Every other module includes this one and nothing below it.
 *
 * Conventions shared by the whole library:
 * - indices, never pointers, in mesh structures: cvt_idx, with CVT_NONE for
 *   "no vertex / no neighbour";
 * - every function that can fail returns cvt_status and writes its results
 *   through out-parameters;
 * - library code never prints and never exits; an internal inconsistency is
 *   returned as CVT_ERR_INTERNAL (CVT_ASSERT), never an abort.
 */
#ifndef CVT_BASE_H
#define CVT_BASE_H

#include <stddef.h>
#include <stdint.h>

typedef uint32_t cvt_idx;
#define CVT_NONE UINT32_MAX

typedef enum cvt_status {
    CVT_OK = 0,
    CVT_ERR_NOMEM,      /* an allocation failed */
    CVT_ERR_INPUT,      /* the caller's input is invalid (NaN, too few points, ...) */
    CVT_ERR_DEGENERATE, /* valid input that has no answer (all points collinear) */
    CVT_ERR_CL,         /* an OpenCL call failed */
    CVT_ERR_IO,         /* a file could not be read or written */
    CVT_ERR_INTERNAL    /* a broken invariant: a bug in cvt */
} cvt_status;

/* Text for a status code; never NULL, points to static storage. */
const char *cvt_status_str(cvt_status s);

/* Allocator hooks (stb / jc_voronoi style).  A NULL cvt_allocator pointer
 * anywhere in the API means the C library's malloc/realloc/free. */
typedef struct cvt_allocator {
    void *(*alloc)(void *ctx, size_t size);
    void *(*realloc)(void *ctx, void *p, size_t old_size, size_t new_size);
    void (*free)(void *ctx, void *p);
    void *ctx;
} cvt_allocator;

void *cvt_alloc(const cvt_allocator *a, size_t size);
void cvt_free(const cvt_allocator *a, void *p);

/* Grows *p (an array of elem-sized items, capacity *cap) to hold at least
 * `need` items.  Capacity grows geometrically and never shrinks; contents are
 * kept.  On failure *p and *cap are unchanged and CVT_ERR_NOMEM is returned. */
cvt_status cvt_grow(const cvt_allocator *a, void **p, size_t *cap, size_t need,
                    size_t elem);

#define CVT_GROW(a, ptr, cap, need) \
    cvt_grow((a), (void **)&(ptr), &(cap), (need), sizeof *(ptr))

/* Diagnostics sink: the library hands messages to an optional callback. */
typedef void (*cvt_log_fn)(void *ctx, const char *msg);

/* Assertions, three levels (as in geogram):
 * CVT_ASSERT        always on and cheap; returns CVT_ERR_INTERNAL from the
 *                   enclosing function (which must return cvt_status);
 * CVT_DEBUG_ASSERT  the same, compiled only when CVT_DEBUG is defined;
 * CVT_CHECK_FULL    whole-structure checks, run by tests and `--check`.  */
#define CVT_ASSERT(cond)                                                      \
    do {                                                                      \
        if (!(cond)) return cvt_internal_error(__FILE__, __LINE__, #cond);    \
    } while (0)
#ifdef CVT_DEBUG
#define CVT_DEBUG_ASSERT(cond) CVT_ASSERT(cond)
#else
#define CVT_DEBUG_ASSERT(cond) ((void)0)
#endif

/* Records where the last internal error happened (thread-local, so it is not
 * shared mutable state) and returns CVT_ERR_INTERNAL. */
cvt_status cvt_internal_error(const char *file, int line, const char *what);
/* "file:line: condition" of the last CVT_ASSERT failure in this thread, or "". */
const char *cvt_last_internal_error(void);
/* Records text (another thread's cvt_last_internal_error, carried to the
 * thread that reports it) as this thread's last internal error and
 * returns CVT_ERR_INTERNAL. */
cvt_status cvt_internal_error_text(const char *text);

/* Propagates a non-OK status. */
#define CVT_TRY(expr)                                                         \
    do {                                                                      \
        cvt_status cvt_try_s_ = (expr);                                       \
        if (cvt_try_s_ != CVT_OK) return cvt_try_s_;                          \
    } while (0)

/* Monotonic wall clock in seconds (for per-phase timings). */
double cvt_now(void);
/* CPU time of the calling thread in seconds: what a phase costs on a shared
 * machine, where wall time also counts other processes. */
double cvt_cpu_now(void);

/* Compensated (Neumaier) summation, for area and energy totals. */
typedef struct cvt_ksum { double s, c; } cvt_ksum;
static inline void cvt_ksum_add(cvt_ksum *k, double x)
{
    double t = k->s + x;
    if ((k->s >= 0 ? k->s : -k->s) >= (x >= 0 ? x : -x))
        k->c += (k->s - t) + x;
    else
        k->c += (x - t) + k->s;
    k->s = t;
}
static inline double cvt_ksum_get(const cvt_ksum *k) { return k->s + k->c; }

/* Deterministic pseudo-random numbers (splitmix64 seeding a xoshiro256**),
 * so that the same seed gives the same points on every platform. */
typedef struct cvt_rng { uint64_t s[4]; } cvt_rng;
void cvt_rng_seed(cvt_rng *r, uint64_t seed);
uint64_t cvt_rng_next(cvt_rng *r);
/* Uniform double in [0, 1). */
double cvt_rng_uniform(cvt_rng *r);

#endif
