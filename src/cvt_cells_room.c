/* cvt_cells_room: the cells' structure, shared by both norms: made, freed,
 * given threads (a pool and a set of arrays a thread), and its buffers
 * grown: the output rows, the polygons a cell is made in, and the rooms
 * of the threads (see cvt_cells.h for why they are sized as they are).
 * The cells themselves: cvt_cells.c (L2) and cvt_cells_linf.c. */
#include "cvt_cells.h"

#include <string.h>

void cvt_cells_init(cvt_cells *c, const cvt_allocator *a)
{
    memset(c, 0, sizeof *c);
    c->alloc = a;
}

void cvt_cells_free(cvt_cells *c)
{
    const cvt_allocator *a = c->alloc;
    cvt_free(a, c->start);
    cvt_free(a, c->vx);
    cvt_free(a, c->vy);
    cvt_free(a, c->sx);
    cvt_free(a, c->sy);
    cvt_free(a, c->fan);
    cvt_free(a, c->cc);
    cvt_free(a, c->cc_in);
    cvt_free(a, c->edges);
    cvt_free(a, c->tvx);
    cvt_free(a, c->tvy);
    cvt_free(a, c->tstart);
    cvt_free(a, c->parts);
    cvt_free(a, c->crew_mem);
    cvt_free(a, c->gbox);
    cvt_cells_set_threads(c, 1);
    cvt_cells_init(c, a);
}

cvt_status cvt_cells_set_threads(cvt_cells *c, int threads)
{
    if (threads < 0 || threads > CVT_POOL_MAX) return CVT_ERR_INPUT;
    if (threads == 0) threads = cvt_pool_cpus();
    if (threads == (c->threads ? c->threads : 1)) return CVT_OK;
    if (c->work) {
        for (int k = 0; k < c->threads; k++) cvt_cells_free(&c->work[k]);
        cvt_free(c->alloc, c->work);
    }
    cvt_pool_delete(c->pool);
    c->pool = NULL, c->work = NULL, c->threads = 1;
    if (threads == 1) return CVT_OK;
    c->work = cvt_alloc(c->alloc, (size_t)threads * sizeof *c->work);
    if (!c->work) return CVT_ERR_NOMEM;
    for (int k = 0; k < threads; k++) cvt_cells_init(&c->work[k], c->alloc);
    cvt_status st = cvt_pool_new(threads, c->alloc, &c->pool);
    if (st != CVT_OK) {
        cvt_free(c->alloc, c->work);
        c->work = NULL;
        return st;
    }
    c->threads = threads;
    return CVT_OK;
}

cvt_status cvt_cells_reserve_vertices(cvt_cells *c, size_t used, size_t extra)
{
    size_t need = used + extra;
    if (need <= c->cap_v) return CVT_OK;
    need += need / 2;
    size_t c1 = c->cap_v, c2 = c->cap_v;
    CVT_TRY(cvt_grow(c->alloc, (void **)&c->vx, &c1, need, sizeof(double)));
    CVT_TRY(cvt_grow(c->alloc, (void **)&c->vy, &c2, need, sizeof(double)));
    c->cap_v = c1 < c2 ? c1 : c2;
    return CVT_OK;
}

cvt_status cvt_cells_reserve_scratch(cvt_cells *c, size_t m)
{
    /* two ping-pong polygons of up to 2m + 1 vertices each */
    size_t need = 2 * (2 * m + 8);
    if (need > c->cap_s) {
        size_t c1 = c->cap_s, c2 = c->cap_s;
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->sx, &c1, need, sizeof(double)));
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->sy, &c2, need, sizeof(double)));
        c->cap_s = c1 < c2 ? c1 : c2;
    }
    if (m + 8 > c->cap_fan)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->fan, &c->cap_fan, m + 8, sizeof(cvt_idx)));
    return CVT_OK;
}

/* *p (capacity *cap items of elem bytes) grown to exactly need items when
 * it holds fewer (cvt_grow's geometric steps would let the threads'
 * capacities leapfrog each other in cvt_cells_even_scratch). */
static cvt_status grow_exact(const cvt_allocator *a, void **p, size_t *cap, size_t need,
                             size_t elem)
{
    if (need <= *cap && *p) return CVT_OK;
    if (need > SIZE_MAX / elem) return CVT_ERR_NOMEM;
    void *q = a ? (a->realloc ? a->realloc(a->ctx, *p, *cap * elem, need * elem) : NULL)
                : realloc(*p, need * elem);
    if (!q) return CVT_ERR_NOMEM;
    *p = q, *cap = need;
    return CVT_OK;
}

cvt_status cvt_cells_thread_room(const cvt_cells *c, cvt_cells *own, size_t all)
{
    size_t need = all > c->cap_v ? all : c->cap_v;
    if (own->cap_v >= need) return CVT_OK;
    size_t c1 = own->cap_v, c2 = own->cap_v;
    CVT_TRY(grow_exact(own->alloc, (void **)&own->vx, &c1, need, sizeof(double)));
    CVT_TRY(grow_exact(own->alloc, (void **)&own->vy, &c2, need, sizeof(double)));
    own->cap_v = c1 < c2 ? c1 : c2;
    return CVT_OK;
}

cvt_status cvt_cells_share_room(const cvt_cells *c, cvt_cells *own, size_t all, size_t piece_room)
{
    size_t share = 2 * (all / (size_t)c->threads) + 2 * piece_room;
    if (share < 4 * piece_room) share = 4 * piece_room;
    if (share > all) share = all;
    if (own->cap_v >= share) return CVT_OK;
    size_t c1 = own->cap_v, c2 = own->cap_v;
    CVT_TRY(grow_exact(own->alloc, (void **)&own->vx, &c1, share, sizeof(double)));
    CVT_TRY(grow_exact(own->alloc, (void **)&own->vy, &c2, share, sizeof(double)));
    own->cap_v = c1 < c2 ? c1 : c2;
    return CVT_OK;
}

cvt_status cvt_cells_output_room(cvt_cells *c, size_t need, size_t all)
{
    if (need <= c->cap_v) return CVT_OK;
    need = need > all ? need : all;
    size_t c1 = c->cap_v, c2 = c->cap_v;
    CVT_TRY(grow_exact(c->alloc, (void **)&c->vx, &c1, need, sizeof(double)));
    CVT_TRY(grow_exact(c->alloc, (void **)&c->vy, &c2, need, sizeof(double)));
    c->cap_v = c1 < c2 ? c1 : c2;
    return CVT_OK;
}

cvt_status cvt_cells_even_scratch(cvt_cells *c)
{
    /* the threads' scratch sets and c's own (the first thread's, when it
     * writes the output itself) */
    size_t s = c->cap_s, f = c->cap_fan, in = c->cap_in;
    for (int w = 0; w < c->threads; w++) {
        const cvt_cells *o = &c->work[w];
        s = o->cap_s > s ? o->cap_s : s, f = o->cap_fan > f ? o->cap_fan : f;
        in = o->cap_in > in ? o->cap_in : in;
    }
    for (int w = -1; w < c->threads; w++) {
        cvt_cells *o = w < 0 ? c : &c->work[w];
        if (o->cap_s < s) {
            size_t c1 = o->cap_s, c2 = o->cap_s;
            CVT_TRY(grow_exact(o->alloc, (void **)&o->sx, &c1, s, sizeof(double)));
            CVT_TRY(grow_exact(o->alloc, (void **)&o->sy, &c2, s, sizeof(double)));
            o->cap_s = c1 < c2 ? c1 : c2;
        }
        if (o->cap_fan < f) CVT_TRY(grow_exact(o->alloc, (void **)&o->fan, &o->cap_fan, f, sizeof(cvt_idx)));
        if (o->cap_in < in) CVT_TRY(grow_exact(o->alloc, (void **)&o->cc_in, &o->cap_in, in, 1));
    }
    return CVT_OK;
}
