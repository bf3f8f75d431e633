/* A tiny test harness: each tests/test_<module>.c is its own program.
 *
 *   static void test_something(void) { CHECK(x == 1); CHECK_NEAR(a, b, 1e-12); }
 *   int main(void) { RUN(test_something); return harness_summary("test_x"); }
 *
 * A failed CHECK records file:line and lets the test go on; SKIP marks the test
 * skipped with a reason that is printed.  The last line a program prints is
 * "<name>: N passed, N failed, N skipped", which tests/run.sh adds up. */
#ifndef CVT_TEST_HARNESS_H
#define CVT_TEST_HARNESS_H

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int h_failed_checks, h_skipped_now;
static int h_pass, h_fail, h_skip;
static const char *h_current;

#define CHECK(cond)                                                          \
    do {                                                                     \
        if (!(cond)) {                                                       \
            if (h_failed_checks++ < 10)                                      \
                fprintf(stderr, "  %s:%d: %s: CHECK(%s) failed\n", __FILE__, \
                        __LINE__, h_current, #cond);                         \
        }                                                                    \
    } while (0)

#define CHECK_MSG(cond, ...)                                                 \
    do {                                                                     \
        if (!(cond)) {                                                       \
            if (h_failed_checks++ < 10) {                                    \
                fprintf(stderr, "  %s:%d: %s: CHECK(%s) failed: ", __FILE__, \
                        __LINE__, h_current, #cond);                         \
                fprintf(stderr, __VA_ARGS__);                                \
                fputc('\n', stderr);                                         \
            }                                                                \
        }                                                                    \
    } while (0)

#define CHECK_OK(expr)                                                       \
    do {                                                                     \
        int h_s_ = (int)(expr);                                              \
        CHECK_MSG(h_s_ == 0, "%s returned status %d", #expr, h_s_);          \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                \
    do {                                                                     \
        double h_a_ = (a), h_b_ = (b), h_t_ = (tol);                         \
        CHECK_MSG(fabs(h_a_ - h_b_) <= h_t_, "%s = %.17g, %s = %.17g, |diff| " \
                  "%.3g > %.3g", #a, h_a_, #b, h_b_, fabs(h_a_ - h_b_), h_t_); \
    } while (0)

/* |a - b| <= rel * max(|a|, |b|) */
#define CHECK_REL(a, b, rel)                                                 \
    do {                                                                     \
        double h_a_ = (a), h_b_ = (b), h_r_ = (rel);                         \
        double h_m_ = fmax(fabs(h_a_), fabs(h_b_));                          \
        CHECK_MSG(fabs(h_a_ - h_b_) <= h_r_ * h_m_, "%s = %.17g, %s = %.17g, " \
                  "relative diff %.3g > %.3g", #a, h_a_, #b, h_b_,           \
                  h_m_ > 0 ? fabs(h_a_ - h_b_) / h_m_ : 0.0, h_r_);          \
    } while (0)

#define SKIP(...)                                                            \
    do {                                                                     \
        h_skipped_now = 1;                                                   \
        fprintf(stderr, "  SKIP %s: ", h_current);                           \
        fprintf(stderr, __VA_ARGS__);                                        \
        fputc('\n', stderr);                                                 \
        return;                                                              \
    } while (0)

#define RUN(fn)                                                              \
    do {                                                                     \
        h_current = #fn;                                                     \
        h_failed_checks = 0;                                                 \
        h_skipped_now = 0;                                                   \
        fn();                                                                \
        if (h_failed_checks) {                                               \
            h_fail++;                                                        \
            fprintf(stderr, "FAIL %s (%d failed checks)\n", #fn,             \
                    h_failed_checks);                                        \
        } else if (h_skipped_now) {                                          \
            h_skip++;                                                        \
            fprintf(stderr, "skip %s\n", #fn);                               \
        } else {                                                             \
            h_pass++;                                                        \
            fprintf(stderr, "ok   %s\n", #fn);                               \
        }                                                                    \
    } while (0)

static inline int harness_summary(const char *name)
{
    printf("%s: %d passed, %d failed, %d skipped\n", name, h_pass, h_fail,
           h_skip);
    return h_fail ? 1 : 0;
}

/* An allocator (for cvt_allocator: h_fail_alloc, h_fail_realloc,
 * h_fail_free, and an h_failing as its context) that fails its fail_at-th
 * call (counting from 0) and counts the blocks it has handed out and not
 * had back; safe on several threads.  Set it up with h_failing_init. */
typedef struct h_failing {
    atomic_long calls, live;
    long fail_at;
} h_failing;

static inline void h_failing_init(h_failing *f, long fail_at)
{
    atomic_init(&f->calls, 0), atomic_init(&f->live, 0), f->fail_at = fail_at;
}

static void *h_fail_alloc(void *ctx, size_t size)
{
    h_failing *f = ctx;
    if (atomic_fetch_add(&f->calls, 1) == f->fail_at) return NULL;
    void *p = malloc(size);
    if (p) atomic_fetch_add(&f->live, 1);
    return p;
}

static void *h_fail_realloc(void *ctx, void *p, size_t old, size_t size)
{
    (void)old;
    h_failing *f = ctx;
    if (atomic_fetch_add(&f->calls, 1) == f->fail_at) return NULL;
    void *q = realloc(p, size);
    if (q && !p) atomic_fetch_add(&f->live, 1);
    return q;
}

static void h_fail_free(void *ctx, void *p)
{
    h_failing *f = ctx;
    if (p) atomic_fetch_sub(&f->live, 1);
    free(p);
}

#endif
