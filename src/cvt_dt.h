/* cvt_dt: incremental Delaunay triangulation (Bowyer-Watson), in the L2 or the
 * L-infinity norm.  One code path; the norm only selects the conflict
 * predicate (incircle or in-square, see cvt_pred.h).
 *
 * Points are inserted in rounds of growing size, each in Hilbert order;
 * each point is located by a visibility walk from
 * the triangles made last, its conflict cavity is found by a search over
 * neighbours, and the cavity is replaced by the fan of the new point.
 * The outside of the convex hull is closed by ghost triangles that share one
 * infinite vertex, so that insertion outside the hull is the same operation.
 *
 * Layout (flat index arrays, structure reused across builds):
 *
 *                 v2                 triangle t has vertices tri_v[3t+0..2],
 *                 /\                 counter-clockwise;
 *       adj[1]   /  \   adj[0]       tri_adj[3t+i] is the triangle across the
 *     (opp. v1) /    \ (opp. v0)     edge opposite vertex i, i.e. the edge
 *              /  t   \              (v[i+1], v[i+2]) (indices mod 3);
 *             /________\             vert_tri[v] is one triangle incident to v.
 *           v0  adj[2]  v1
 *              (opp. v2)
 *
 * After a build, triangles [0, n_tri) are the finite ones and
 * [n_tri, n_tri + n_ghost) the ghosts.  A ghost has the infinite vertex
 * (index n_points, CVT_DT_INF(dt)) at local index 2, and its finite neighbour
 * across tri_adj[3t+2]; its vertices 0 -> 1 run clockwise around the hull.
 *
 * Duplicates: a point equal to an earlier one (in insertion order) is not
 * inserted; dup_of[i] is the index of the point it was merged into (dup_of[i]
 * == i for every inserted point) and vert_tri[i] is CVT_NONE.
 *
 * Ownership: the structure owns every array in it; the caller owns xy and
 * keeps it alive, unchanged, for as long as the triangulation is read.
 */
#ifndef CVT_DT_H
#define CVT_DT_H

#include "cvt_base.h"
#include "cvt_pred.h"

typedef enum cvt_norm { CVT_NORM_L2 = 0, CVT_NORM_LINF = 1 } cvt_norm;

typedef struct cvt_dt_stats {
    size_t n_points, n_duplicates, n_tri, n_hull;
    size_t walk_steps, flips, cavity_shrinks;
    int repaired;         /* last rebuild was done by flips, not reinsertion */
    size_t n_reinserted;  /* vertices the last rebuild took out and put back */
    double t_sort, t_insert, t_repair; /* seconds, last build or rebuild */
    /* L-inf: 1 when the settling pass (cvt_dt.c, linf_settle) stopped on a
     * work bound with triangles still to look at, 2 when it left one it had
     * found with a point strictly inside its square and could not fix (one
     * touching the hull aside: it may be unavoidable, see
     * cvt_dt_check_squares): the triangulation may then hold such
     * triangles, which cvt_dt_check_squares finds.  0 when no pass
     * left one it knows of; that is no proof either (a triangle no pass
     * flagged is never searched), and the exact answer is again
     * cvt_dt_check_squares'.  Before it says 2, the build has taken the
     * points inside such triangles out and put them back (cvt_dt.c,
     * linf_reinsert).  No tested set has come near the bounds, and none
     * ends with 2 (points on 45-degree lines moved by about 1e-12 needed
     * the reinsertion, tests/test_dt_linf_stress.c). */
    int linf_unsettled;
    cvt_pred_counts pred;
} cvt_dt_stats;

typedef struct cvt_dt {
    cvt_norm norm;
    const cvt_allocator *alloc;
    const double *xy;  /* borrowed: 2 * n_points doubles */
    size_t n_points;
    size_t n_tri, n_ghost;

    cvt_idx *tri_v, *tri_adj; /* 3 * (n_tri + n_ghost) each */
    cvt_idx *vert_tri;        /* n_points + 1 (the last is the infinite vertex) */
    cvt_idx *dup_of;          /* n_points */
    cvt_idx *order;           /* insertion order, n_points */
    cvt_dt_stats stats;
    /* L-inf: the settling pass's work bounds, as a multiple of the
     * defaults (0 means 1; cvt_dt_init sets 0).  Larger settles harder
     * sets at more cost; smaller bounds the time spent on sets full of
     * shared coordinates (stats.linf_unsettled says when that left work). */
    double linf_effort;

    /* scratch, reused; see cvt_dt.c */
    size_t cap_tri, cap_pts;
    cvt_idx *first_of;
    cvt_idx *stack;
    size_t cap_stack;
    cvt_idx *bnd;             /* cavity boundary, 4 words an edge */
    size_t cap_bnd;
    double *ipts;             /* during insertion: coordinates in insertion
                                 order; afterwards: the coordinates the
                                 triangulation was made for, caller order */
    cvt_idx *rm;              /* rebuild: removed vertices and a neighbour */
    size_t cap_rm, n_free;
    cvt_idx free_head;        /* n_free dead slots, linked through tri_v */
    size_t last_round;        /* insertion index where the last round of
                                 the order starts (see hilbert_sort) */
    size_t reuse_from;        /* insertion reuses only slots from here on */
    int keep_hints;           /* insertion maintains vert_tri */
    int hull_touched;         /* an insertion changed a ghost */
    const double *cur;        /* coordinates the predicates read */
    const cvt_idx *ids;       /* tie-break index of a vertex (NULL: itself) */
    int built;
} cvt_dt;

#define CVT_DT_INF(dt) ((cvt_idx)(dt)->n_points)

/* Prepares an empty triangulation (no allocation).  a may be NULL. */
void cvt_dt_init(cvt_dt *dt, cvt_norm norm, const cvt_allocator *a);
/* Releases every array; dt can be initialised again. */
void cvt_dt_free(cvt_dt *dt);

/* Triangulates n points xy[2i], xy[2i+1].  Errors: CVT_ERR_INPUT for n < 3,
 * n >= 2^31, a non-finite coordinate, or a nonzero coordinate more than 2^400
 * times smaller in magnitude than the largest (the exact predicates' range:
 * 1e-300 next to 1 would underflow); CVT_ERR_DEGENERATE when all points
 * are collinear (or coincide); CVT_ERR_NOMEM.  On error dt holds no valid
 * triangulation but can be built again. */
cvt_status cvt_dt_build(cvt_dt *dt, const double *xy, size_t n);

/* Triangulates new positions of the same n points (xy may be the same array,
 * updated in place; the structure keeps a copy of the positions it was made
 * for).  Allocates nothing once the structure has grown.  It repairs the
 * previous triangulation by edge flips, after taking out (and finally
 * putting back) one vertex of each triangle that turned over; when that
 * would need a hull vertex or many vertices, it re-inserts all points in the
 * previous order.  In L2 the result is the same triangulation a fresh build
 * gives (same triangles, maybe numbered differently).  In L-inf it has the
 * guarantees of a build (a valid triangulation, in-square flips and the
 * global pass), not necessarily its triangles where squares tie; the same
 * sequence of builds and rebuilds always gives the same result. */
cvt_status cvt_dt_rebuild(cvt_dt *dt, const double *xy);

/* Whole-structure check (CVT_CHECK_FULL level): symmetric adjacency,
 * counter-clockwise finite triangles, Euler's formula, a convex hull closed by
 * ghosts, and (L2) the empty-circle test across every interior edge, all with
 * exact predicates.  In L-inf local tests prove nothing about the squares
 * (ties break the local-to-global step), so none is made here:
 * cvt_dt_check_squares searches every square instead.  Returns CVT_OK or
 * CVT_ERR_INTERNAL with a description in why. */
cvt_status cvt_dt_check(const cvt_dt *dt, char *why, size_t why_len);

/* L-inf: the global empty-square check (slow; `cvt triangulate --check`).
 * Every finite triangle with a circumsquare (unique, or sliding: the
 * rectangle common to its squares, cvt_insquare_region) is searched, over a
 * grid of the points, for a point strictly inside that region
 * (cvt_insquare_strict, exact).  *holding: the triangles that hold one (the
 * first is described in why); *on_hull (unless NULL): how many of them
 * have a vertex on the hull.  Those may be unavoidable: the L-inf Delaunay
 * graph need not cover the convex hull, and a triangle filling a pocket it
 * leaves there can have no empty square whatever the triangulation.  (No
 * tested set keeps one: near the hull such triples tend to have no
 * circumsquare at all, and the settling pass fixes those that can be.)
 * Errors: CVT_ERR_INPUT (an L2 triangulation), CVT_ERR_NOMEM. */
cvt_status cvt_dt_check_squares(const cvt_dt *dt, size_t *holding, size_t *on_hull, char *why,
                                size_t why_len);

#endif
