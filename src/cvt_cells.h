/* cvt_cells: Voronoi cells as the dual of a cvt_dt, in the triangulation's
 * norm, clipped to a domain.  The result is the contract between the
 * geometry (host) and the centroid backends (serial C or OpenCL):
 *
 *   cell i is the counter-clockwise polygon with vertices
 *   (vx[k], vy[k]) for k in [start[i], start[i+1]),
 *
 * star-shaped about generator i (convex in L2), without a repeated first
 * vertex.  Cells are listed in generator (input) order; a duplicate
 * generator (dt->dup_of[i] != i) has an empty cell.  The cells partition the
 * domain.
 *
 * Ownership: the struct owns its arrays, which grow and never shrink, so that
 * building the cells of every Lloyd iteration allocates nothing once sizes
 * have settled.  Pointers into it stay valid until the next build or free.
 */
#ifndef CVT_CELLS_H
#define CVT_CELLS_H

#include "cvt_base.h"
#include "cvt_domain.h"
#include "cvt_dt.h"
#include "cvt_pool.h"

typedef struct cvt_cells {
    size_t n;           /* generators */
    cvt_idx *start;     /* n + 1 */
    double *vx, *vy;    /* start[n] vertices */
    size_t cap_n, cap_v;
    const cvt_allocator *alloc;
    /* scratch, reused: clipping buffers, triangle fans, circumcentres */
    double *sx, *sy;
    size_t cap_s;
    cvt_idx *fan;
    size_t cap_fan;
    double *cc;         /* circumcentres of the triangles (L2) */
    size_t cap_cc;
    unsigned char *cc_in; /* 1 when the circumcentre lies in the domain */
    size_t cap_in;
    double *edges;      /* the domain's edge lines: unit normal and offset */
    size_t cap_edges;
    double *tvx, *tvy;  /* generators numbered at random: L2, the cells made
                           before the rows are laid out (see cvt_cells.c);
                           L-inf, the renumbered points and the cells made
                           before their gather (see cvt_cells_linf.c) */
    size_t cap_t;
    cvt_idx *tstart;    /* the same: L2, row lengths and starts, marked
                           cells (a thread's scratch: its row counts);
                           L-inf, the renumbering's index arrays */
    size_t cap_ts;
    size_t n_clipped;   /* cells that needed clipping in the last build */
    /* threads (cvt_cells_set_threads): the pool, and one scratch set a
     * thread (its own cells, fans, polygons, marks) with the pieces'
     * table in parts */
    cvt_pool *pool;
    struct cvt_cells *work;
    int threads;
    size_t *parts;
    size_t cap_parts;
    unsigned char *crew_mem; /* the L-inf build's per-thread state */
    size_t cap_crew_mem;
    double *gbox;       /* L-inf, sets of ties everywhere: the grid's bucket
                           and column boxes (see cvt_cells_linf.c) */
    size_t cap_gbox;
} cvt_cells;

void cvt_cells_init(cvt_cells *c, const cvt_allocator *a);
void cvt_cells_free(cvt_cells *c);

/* Threads for the builds: 1 (the default) builds in the calling thread;
 * k > 1 starts a pool of k - 1 more that the builds share out (in both
 * norms, from a few thousand generators on); 0 means one a processor online.
 * The cells are the same, bit for bit, for every count.  With more than
 * one, c's allocator is called from several threads (malloc may be).
 * The pool lives until the next call or cvt_cells_free.  Errors:
 * CVT_ERR_INPUT (k < 0 or k > CVT_POOL_MAX), CVT_ERR_NOMEM (no memory or
 * no thread; c is then left with 1). */
cvt_status cvt_cells_set_threads(cvt_cells *c, int threads);

/* Builds the cells of dt's points, clipped to dom, in dt's norm.
 * Preconditions: dt is built; every point lies in dom (callers check at the
 * API entry, see cvt_domain_contains); dom is convex for now (CVT_ERR_INPUT
 * otherwise).  Errors: CVT_ERR_NOMEM, CVT_ERR_INTERNAL. */
cvt_status cvt_cells_build(const cvt_dt *dt, const cvt_domain *dom,
                           cvt_cells *c);

/* Internal: the L-infinity construction (cvt_cells_linf.c), called by
 * cvt_cells_build with c->start already sized for dt->n_points + 1. */
cvt_status cvt_cells_build_linf(const cvt_dt *dt, const cvt_domain *dom,
                                cvt_cells *c);

/* Internal helpers shared by both norms: make room for `extra` more
 * vertices after the first `used`, and scratch for polygons of m vertices
 * and fans of m triangles. */
cvt_status cvt_cells_reserve_vertices(cvt_cells *c, size_t used, size_t extra);
cvt_status cvt_cells_reserve_scratch(cvt_cells *c, size_t m);

/* Internal, for the threaded builds (called in the calling thread).  Which
 * thread takes which pieces changes from build to build, so nothing a
 * thread sizes may depend on it, or its arrays could grow inside a Lloyd
 * loop: cvt_cells_thread_room sizes the caller's thread's arrays own
 * (c->work[0], or c) for all of a build's vertices (at least all, and as
 * many as c's output holds); cvt_cells_share_room sizes another thread's
 * to a share of all, twice its even part plus two pieces (piece_room
 * vertices each, at least four pieces, at most all): such a thread takes
 * no more pieces once its room left might not hold one, and the caller's
 * thread makes the rest, so memory does not grow with the threads.
 * cvt_cells_even_scratch, after a build, grows every thread's scratch
 * (polygons, fan, flags) to the largest any thread has, so the next build
 * finds in every thread the room one of them needed: growth then follows
 * what the cells need, as on one thread. */
cvt_status cvt_cells_thread_room(const cvt_cells *c, cvt_cells *own, size_t all);
cvt_status cvt_cells_share_room(const cvt_cells *c, cvt_cells *own, size_t all, size_t piece_room);
cvt_status cvt_cells_even_scratch(cvt_cells *c);
/* For the output that the threads' pieces are joined or gathered into:
 * room for need vertices (contents kept), grown when it must to exactly
 * need or the threads' `all`, whichever is larger, with no slack: a larger output would make
 * cvt_cells_thread_room grow every thread's arrays in the next build. */
cvt_status cvt_cells_output_room(cvt_cells *c, size_t need, size_t all);

#endif
