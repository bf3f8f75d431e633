/* cvt_base: see cvt_base.h. */
#define _POSIX_C_SOURCE 200809L
#include "cvt_base.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *cvt_status_str(cvt_status s)
{
    switch (s) {
    case CVT_OK: return "ok";
    case CVT_ERR_NOMEM: return "out of memory";
    case CVT_ERR_INPUT: return "invalid input";
    case CVT_ERR_DEGENERATE: return "degenerate input";
    case CVT_ERR_CL: return "OpenCL error";
    case CVT_ERR_IO: return "input/output error";
    case CVT_ERR_INTERNAL: return "internal error";
    }
    return "unknown status";
}

void *cvt_alloc(const cvt_allocator *a, size_t size)
{
    if (size == 0) size = 1;
    return a ? a->alloc(a->ctx, size) : malloc(size);
}

void cvt_free(const cvt_allocator *a, void *p)
{
    if (!p) return;
    if (a)
        a->free(a->ctx, p);
    else
        free(p);
}

cvt_status cvt_grow(const cvt_allocator *a, void **p, size_t *cap, size_t need,
                    size_t elem)
{
    if (need <= *cap && *p) return CVT_OK;
    size_t ncap = *cap ? *cap : 16;
    while (ncap < need) {
        if (ncap > SIZE_MAX / 2) return CVT_ERR_NOMEM;
        ncap += ncap / 2 + 8;
    }
    if (ncap > SIZE_MAX / elem) return CVT_ERR_NOMEM;
    void *q;
    if (a)
        q = a->realloc ? a->realloc(a->ctx, *p, *cap * elem, ncap * elem) : NULL;
    else
        q = realloc(*p, ncap * elem);
    if (!q) return CVT_ERR_NOMEM;
    *p = q;
    *cap = ncap;
    return CVT_OK;
}

static _Thread_local char last_internal[256];

cvt_status cvt_internal_error(const char *file, int line, const char *what)
{
    const char *base = strrchr(file, '/');
    snprintf(last_internal, sizeof last_internal, "%s:%d: %s",
             base ? base + 1 : file, line, what);
    return CVT_ERR_INTERNAL;
}

const char *cvt_last_internal_error(void) { return last_internal; }

cvt_status cvt_internal_error_text(const char *text)
{
    snprintf(last_internal, sizeof last_internal, "%s", text);
    return CVT_ERR_INTERNAL;
}

double cvt_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double cvt_cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

void cvt_rng_seed(cvt_rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++) r->s[i] = splitmix64(&seed);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t cvt_rng_next(cvt_rng *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double cvt_rng_uniform(cvt_rng *r)
{
    return (double)(cvt_rng_next(r) >> 11) * 0x1.0p-53;
}
