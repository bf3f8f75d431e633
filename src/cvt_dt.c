/* cvt_dt: incremental Bowyer-Watson Delaunay triangulation.  See cvt_dt.h
 * for the layout.
 *
 * Insertion of point p:
 *   1. locate: a visibility walk from the last triangle made (points arrive
 *      in Hilbert order, so it is a few steps away; in a build the walk
 *      starts from the triangle of the last fan that faces the point, see
 *      turn_to, and mostly ends there).  The edge tested first
 *      rotates pseudo-randomly, which makes the walk terminate on any
 *      triangulation (an L-inf one need not be Delaunay in the L2 sense); a
 *      step bound with a linear scan behind it guards against the worst case.
 *   2. cavity: every triangle in conflict with p (circumcircle or
 *      circumsquare contains p), found by a search over neighbours from the
 *      located one.  A ghost triangle (a, b, inf) conflicts when p lies
 *      strictly outside its hull edge, or on the segment ab itself.
 *   3. fan: the cavity's boundary edges (u, v) become triangles (u, v, p).
 *      Cavity slots are reused first, so the arrays never have holes.
 *
 * In L2 the conflict region is always a star-shaped disk (the predicate is a
 * consistent lifting, exact, with symbolic ties).  In L-inf it need not be
 * (DESIGN.md, "Known pitfalls"): the cavity is shrunk to the part whose
 * boundary p sees, and if that still is not a disk without interior
 * vertices, to the triangle(s) that contain p.  Shrinks are counted.
 *
 * Rebuild (L2): when every finite triangle kept its orientation and the hull
 * stays convex, the old triangulation is a valid triangulation of the new
 * positions and Lawson flips with the same symbolic predicate take it to the
 * unique (perturbed) Delaunay triangulation, which is what a fresh build
 * makes.  Where a few triangles turned over, one vertex of each is first
 * taken out (at the old positions, which the triangulation is valid for and
 * which ipts keeps), and put back by insertion after the flips; see
 * repair_moved.  Otherwise the points are re-inserted in the previous order.
 */
#include "cvt_dt.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NXT(i) ((i) == 2 ? 0 : (i) + 1)
#define PRV(i) ((i) == 0 ? 2 : (i) - 1)

/* tri_v[3t] of a free slot, between vertex removal and re-insertion in a
 * rebuild (see kill_tri) */
#define DEAD CVT_NONE

/* Boundary edge of a cavity: (u, v) counter-clockwise seen from inside,
 * `outer` the triangle across it and `oe` the local index in `outer` of the
 * vertex opposite the edge. */
typedef struct bedge {
    cvt_idx u, v, outer, oe;
} bedge;

/* Coordinates of vertex v.  During insertion vertices are numbered in
 * insertion order (see hilbert_sort) and read from a copy of the points in that order,
 * which keeps neighbours close in memory; afterwards they are the caller's
 * indices into the caller's array.  ID gives the index the symbolic
 * tie-breaks use, always the caller's, so that a build and a repair by flips
 * break ties the same way. */
static const double *P(const cvt_dt *dt, cvt_idx v) { return dt->cur + 2 * (size_t)v; }
static cvt_idx ID(const cvt_dt *dt, cvt_idx v) { return dt->ids ? dt->ids[v] : v; }

/* ------------------------------------------------------------------ */
/* memory */

void cvt_dt_init(cvt_dt *dt, cvt_norm norm, const cvt_allocator *a)
{
    memset(dt, 0, sizeof *dt);
    dt->norm = norm;
    dt->alloc = a;
}

void cvt_dt_free(cvt_dt *dt)
{
    const cvt_allocator *a = dt->alloc;
    cvt_free(a, dt->tri_v);
    cvt_free(a, dt->tri_adj);
    cvt_free(a, dt->vert_tri);
    cvt_free(a, dt->dup_of);
    cvt_free(a, dt->order);
    cvt_free(a, dt->first_of);
    cvt_free(a, dt->stack);
    cvt_free(a, dt->ipts);
    cvt_free(a, dt->bnd);
    cvt_free(a, dt->rm);
    cvt_norm norm = dt->norm;
    cvt_dt_init(dt, norm, a);
}

/* Replaces *p, holding `old` items, by a block of exactly `need` items,
 * contents kept.  The per-point and per-triangle arrays have sizes known in
 * advance, and cvt_grow's geometric rounding would add up to half again to
 * the largest of them. */
static cvt_status resize_exact(const cvt_allocator *a, void **p, size_t old,
                               size_t need, size_t elem)
{
    if (need > SIZE_MAX / elem) return CVT_ERR_NOMEM;
    void *q = cvt_alloc(a, need * elem);
    if (!q) return CVT_ERR_NOMEM;
    if (*p) {
        memcpy(q, *p, (old < need ? old : need) * elem);
        cvt_free(a, *p);
    }
    *p = q;
    return CVT_OK;
}

/* Grows the triangle arrays to hold `need` triangles plus one spare slot
 * used while moving triangles: exactly, for a build (a triangulation of n
 * points with its ghosts has 2n - 2 triangles at most), or with some slack
 * for a growth nobody predicted. */
static cvt_status reserve_tri(cvt_dt *dt, size_t need, int exact)
{
    need += 1;
    if (need <= dt->cap_tri) return CVT_OK;
    size_t cap = exact ? need : need + need / 4 + 16;
    const cvt_allocator *a = dt->alloc;
    CVT_TRY(resize_exact(a, (void **)&dt->tri_v, 3 * dt->cap_tri, 3 * cap, sizeof(cvt_idx)));
    CVT_TRY(resize_exact(a, (void **)&dt->tri_adj, 3 * dt->cap_tri, 3 * cap, sizeof(cvt_idx)));
    dt->cap_tri = cap;
    return CVT_OK;
}

static cvt_status reserve_pts(cvt_dt *dt, size_t n)
{
    if (n <= dt->cap_pts) return CVT_OK;
    const cvt_allocator *a = dt->alloc;
    size_t m = dt->cap_pts;
    CVT_TRY(resize_exact(a, (void **)&dt->vert_tri, m ? m + 1 : 0, n + 1, sizeof(cvt_idx)));
    CVT_TRY(resize_exact(a, (void **)&dt->dup_of, m, n, sizeof(cvt_idx)));
    CVT_TRY(resize_exact(a, (void **)&dt->order, m, n, sizeof(cvt_idx)));
    CVT_TRY(resize_exact(a, (void **)&dt->first_of, m ? m + 1 : 0, n + 1, sizeof(cvt_idx)));
    CVT_TRY(resize_exact(a, (void **)&dt->ipts, m ? 2 * m + 2 : 0, 2 * n + 2, sizeof(double)));
    dt->cap_pts = n;
    return CVT_OK;
}

/* The search stack holds cavity triangles and boundary edges; it grows on
 * demand (rarely: cavities are small) and keeps its size. */
static cvt_status reserve_stack(cvt_dt *dt, size_t need)
{
    if (need <= dt->cap_stack) return CVT_OK;
    return cvt_grow(dt->alloc, (void **)&dt->stack, &dt->cap_stack, need,
                    sizeof(cvt_idx));
}

/* ------------------------------------------------------------------ */
/* Hilbert order */

/* Hilbert keys, four levels of the curve per table lookup.  Walking down
 * the levels, the curve's sub-square is the unit square reflected through
 * its anti-diagonal and/or turned over (x, y -> 1 - x, 1 - y); those two
 * bits are the state.  A cell's quadrant digit at one level is
 * (3 rx) ^ ry with (rx, ry) its bits in the current frame; then ry = 0
 * swaps the frame, and rx = 1, ry = 0 also reflects it.  tab[state][xn][yn],
 * xn and yn four bits of x and y, holds the eight digit bits and the state
 * that follows.  Built per sort, on the stack (a few thousand operations). */
enum { HILBERT_TAB = 4 * 256 };

static void hilbert_table(uint16_t *tab)
{
    for (unsigned st = 0; st < 4; st++)
        for (unsigned xn = 0; xn < 16; xn++)
            for (unsigned yn = 0; yn < 16; yn++) {
                unsigned flip = st & 1u, swap = st >> 1, d = 0;
                for (int l = 3; l >= 0; l--) {
                    unsigned ox = (xn >> l) & 1u, oy = (yn >> l) & 1u;
                    unsigned rx = (swap ? oy : ox) ^ flip, ry = (swap ? ox : oy) ^ flip;
                    d = (d << 2) | ((3u * rx) ^ ry);
                    if (rx && !ry) flip ^= 1u;
                    if (!ry) swap ^= 1u;
                }
                tab[st * 256 + xn * 16 + yn] = (uint16_t)(d | (flip | swap << 1) << 8);
            }
}

/* Index of cell (x, y) of a 2^L x 2^L grid along the Hilbert curve, L a
 * multiple of 4. */
static uint32_t hilbert_key(const uint16_t *tab, uint32_t x, uint32_t y, int levels)
{
    uint32_t d = 0, st = 0;
    for (int l = levels - 4; l >= 0; l -= 4) {
        uint32_t e = tab[st * 256 + ((x >> l) & 15u) * 16 + ((y >> l) & 15u)];
        d = (d << 8) | (e & 255u);
        st = e >> 8;
    }
    return d;
}

/* Round of a point in the insertion order, 0..3, from a hash of its
 * coordinates: 3 for 7/8 of the points, 2 for 7/64, and so on.  A hash of
 * the position rather than of the index puts equal points in the same round
 * (-0.0 + 0.0 is +0.0), so that duplicates still meet in index order. */
static uint32_t brio_round(double x, double y)
{
    uint64_t bx, by;
    x += 0.0, y += 0.0;
    memcpy(&bx, &x, sizeof bx);
    memcpy(&by, &y, sizeof by);
    uint64_t z = (bx * 0x9e3779b97f4a7c15u) ^ by;
    z ^= z >> 31;
    z *= 0xbf58476d1ce4e5b9u;
    z ^= z >> 29;
    uint32_t u = (uint32_t)(z >> 32);
    return u >= 1u << 29 ? 3u : u >= 1u << 26 ? 2u : u >= 1u << 23 ? 1u : 0u;
}

/* Sorts the points along a Hilbert curve over their bounding box, on a grid
 * just fine enough to separate them (2^L cells a side, 4^L > 16 n): keys
 * (hilbert << 32 | index) radix-sorted on the upper half, stable, so equal
 * keys stay in index order and the order is deterministic.  The points go
 * in rounds (brio_round; a biased randomized insertion order,
 * Amenta, Choi and Rote 2003), each along the curve: the round is the key's
 * top part.  Every round after the first lands on a triangulation that
 * already spans the whole set coarsely, so a point's cavity is that of a
 * random insertion (about 4 triangles); a single pass along the curve
 * instead inserts at the edge of the filled part, where long triangles
 * reach across the empty rest, and cavities are half as large again.  The
 * L-inf triangulation is not unique and depends on the insertion order,
 * which is a function of the coordinates alone, so it stays deterministic.
 * The keys live in the triangle arrays, which are empty until insertion
 * starts. */
static void hilbert_sort(cvt_dt *dt, size_t n, double x0, double y0, double x1,
                         double y1)
{
    uint64_t *k = (uint64_t *)(void *)dt->tri_adj, *t = k + n;
    const int rb = 2; /* bits of the round */
    int levels = 4;
    while (2 * levels + rb < 32 && ((size_t)1 << (2 * levels)) < 16 * n) levels++;
    double w = x1 - x0, h = y1 - y0, s = w > h ? w : h;
    double cells = (double)(1u << levels) - 1.0;
    double scale = s > 0 ? cells / s : 0.0;
    /* the key of an L-level grid is the leading 2L bits of the key of the
     * same cells on a finer grid (the curve refines itself), so the cells
     * are computed on 2^L4 with L4 the next multiple of 4 */
    uint16_t tab[HILBERT_TAB];
    hilbert_table(tab);
    int l4 = (levels + 3) & ~3, pad = l4 - levels;
    size_t fine = 0;
    for (size_t i = 0; i < n; i++) {
        double x = dt->xy[2 * i], y = dt->xy[2 * i + 1];
        double fx = (x - x0) * scale, fy = (y - y0) * scale;
        uint32_t ix = fx >= cells ? (uint32_t)cells : (uint32_t)fx;
        uint32_t iy = fy >= cells ? (uint32_t)cells : (uint32_t)fy;
        uint32_t key = hilbert_key(tab, ix << pad, iy << pad, l4) >> (2 * pad);
        uint32_t r = brio_round(x, y);
        key |= r << (2 * levels);
        fine += r == 3;
        k[i] = ((uint64_t)key << 32) | (uint64_t)i;
    }
    dt->last_round = n - fine;
    /* LSD radix sort on the upper half, in as few passes of at most 13
     * bits as the key length allows; the last pass writes the order */
    enum { BITS = 13, B = 1 << BITS };
    uint32_t cnt[B];
    int total = 2 * levels + rb, passes = (total + BITS - 1) / BITS;
    int digit = (total + passes - 1) / passes;
    uint64_t mask = ((uint64_t)1 << digit) - 1;
    for (int p = 0, shift = 32; p < passes; p++, shift += digit) {
        memset(cnt, 0, sizeof cnt);
        for (size_t i = 0; i < n; i++) cnt[(k[i] >> shift) & mask]++;
        uint32_t sum = 0;
        for (int b = 0; b < B; b++) {
            uint32_t c = cnt[b];
            cnt[b] = sum;
            sum += c;
        }
        if (p == passes - 1) {
            for (size_t i = 0; i < n; i++)
                dt->order[cnt[(k[i] >> shift) & mask]++] = (cvt_idx)(k[i] & 0xffffffffu);
            break;
        }
        for (size_t i = 0; i < n; i++) t[cnt[(k[i] >> shift) & mask]++] = k[i];
        uint64_t *sw = k;
        k = t;
        t = sw;
    }
}

/* ------------------------------------------------------------------ */
/* predicates on triangles */

/* cvt_orient2d, exact, counted as it counts; where its filter cannot
 * decide and one of the two products of the determinant is exactly zero
 * (two of the points share a coordinate), the sign is that of the other
 * product, the product of the signs of two differences (see orient in
 * cvt_pred_linf.c), without the expansion: on points on lines, cavity
 * edges along a line with the new point on it. */
static inline int orient_c(const double *a, const double *b, const double *c,
                           cvt_pred_counts *k)
{
    int s = cvt_orient2d_filter(a, b, c);
    k->orient++;
    if (CVT_PRED_LIKELY(s != 0)) return s;
    k->orient_exact++;
    double adx = a[0] - c[0], bdy = b[1] - c[1], ady = a[1] - c[1], bdx = b[0] - c[0];
    if (adx == 0.0 || bdy == 0.0) return -(((ady > 0.0) - (ady < 0.0)) * ((bdx > 0.0) - (bdx < 0.0)));
    if (ady == 0.0 || bdx == 0.0) return ((adx > 0.0) - (adx < 0.0)) * ((bdy > 0.0) - (bdy < 0.0));
    return cvt_orient2d_exact(a, b, c);
}

static int same_point(const double *a, const double *b)
{
    return a[0] == b[0] && a[1] == b[1];
}

/* p strictly inside the segment ab, p known to be on the line ab. */
static int strictly_between(const double *a, const double *b, const double *p)
{
    if (a[0] != b[0])
        return a[0] < b[0] ? (a[0] < p[0] && p[0] < b[0])
                           : (b[0] < p[0] && p[0] < a[0]);
    return a[1] < b[1] ? (a[1] < p[1] && p[1] < b[1])
                       : (b[1] < p[1] && p[1] < a[1]);
}

static int is_ghost(const cvt_dt *dt, cvt_idx t)
{
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    const cvt_idx inf = CVT_DT_INF(dt);
    return v[0] == inf || v[1] == inf || v[2] == inf;
}

/* The slow part of conflict(): ghosts, and finite triangles whose L2 filter
 * could not decide. */
static int conflict_slow(cvt_dt *dt, cvt_idx t, cvt_idx ip)
{
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    const cvt_idx inf = CVT_DT_INF(dt);
    const double *p = P(dt, ip);
    int k = v[0] == inf ? 0 : v[1] == inf ? 1 : v[2] == inf ? 2 : -1;
    if (k >= 0) {
        /* ghost (a, b, inf) counter-clockwise: it covers the open half-plane
         * left of a -> b, i.e. outside the hull edge b -> a */
        cvt_idx a = v[NXT(k)], b = v[PRV(k)];
        int o = cvt_orient2d(P(dt, a), P(dt, b), p, &dt->stats.pred);
        if (o != 0) return o > 0;
        return strictly_between(P(dt, a), P(dt, b), p);
    }
    if (dt->norm == CVT_NORM_L2) {
        dt->stats.pred.incircle++;
        return cvt_incircle_sos_exact(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), p,
                                      ID(dt, v[0]), ID(dt, v[1]), ID(dt, v[2]),
                                      ID(dt, ip), &dt->stats.pred) > 0;
    }
    return cvt_insquare(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), p, ID(dt, v[0]),
                        ID(dt, v[1]), ID(dt, v[2]), ID(dt, ip), &dt->stats.pred) > 0;
}

/* Does point p (index ip) conflict with triangle t?  In L2 the inline filter
 * decides nearly every call.  While dt->cur is the insertion copy, the
 * infinite vertex has NaN coordinates there (see insert_all), so a ghost
 * fails the filter and reaches the slow path without a test of its own;
 * on the caller's array (re-insertion in a rebuild) ghosts are tested. */
/* cvt_insquare on vertices, with the index lookups of the tie-break only
 * where the filter leaves the case open */
static inline int insquare(cvt_dt *dt, cvt_idx a, cvt_idx b, cvt_idx c, cvt_idx d)
{
    int s = cvt_insquare_filter(P(dt, a), P(dt, b), P(dt, c), P(dt, d));
    dt->stats.pred.insquare++;
    if (CVT_PRED_LIKELY(s != 0)) return s;
    return cvt_insquare_exact(P(dt, a), P(dt, b), P(dt, c), P(dt, d), ID(dt, a), ID(dt, b),
                              ID(dt, c), ID(dt, d), &dt->stats.pred);
}

/* Do two of a, b and c share a coordinate?  Every triple the two tests
 * treat differently does, so where none is shared the in-square filter's
 * answer is the construction's as well (and random points never share
 * one). */
static inline int shares_coord(const double *a, const double *b, const double *c)
{
#ifdef CVT_INSQUARE_SSE2
    __m128d pa = _mm_loadu_pd(a), pb = _mm_loadu_pd(b), pc = _mm_loadu_pd(c);
    __m128d eq = _mm_or_pd(_mm_or_pd(_mm_cmpeq_pd(pa, pb), _mm_cmpeq_pd(pa, pc)),
                           _mm_cmpeq_pd(pb, pc));
    return _mm_movemask_pd(eq) != 0;
#else
    return (a[0] == b[0]) | (a[0] == c[0]) | (b[0] == c[0]) | (a[1] == b[1]) |
           (a[1] == c[1]) | (b[1] == c[1]);
#endif
}

/* cvt_insquare_build on vertices: the filter's +1 (strictly inside the
 * in-square region, so inside the construction's) always stands, its -1
 * where no coordinate is shared */
static inline int insquare_build(cvt_dt *dt, cvt_idx a, cvt_idx b, cvt_idx c, cvt_idx d)
{
    const double *pa = P(dt, a), *pb = P(dt, b), *pc = P(dt, c);
    int s = cvt_insquare_filter(pa, pb, pc, P(dt, d));
    dt->stats.pred.insquare++;
    if (CVT_PRED_LIKELY(s > 0) || (CVT_PRED_LIKELY(s < 0) && !shares_coord(pa, pb, pc)))
        return s;
    return cvt_insquare_build(pa, pb, pc, P(dt, d), ID(dt, a), ID(dt, b), ID(dt, c),
                              ID(dt, d), s, &dt->stats.pred);
}

static int conflict_linf(cvt_dt *dt, cvt_idx t, cvt_idx ip)
{
    /* the in-square filter compares coordinates, which NaN would not route
     * reliably: ghosts are told apart by index here (without branches: the
     * indices are read for the test anyway) */
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    const cvt_idx inf = CVT_DT_INF(dt);
    cvt_idx a = v[0], b = v[1], c = v[2];
    if ((a == inf) | (b == inf) | (c == inf)) return conflict_slow(dt, t, ip);
    return insquare_build(dt, a, b, c, ip) > 0;
}

/* Kept small, so that the L2 path inlines into the cavity search. */
static inline int conflict(cvt_dt *dt, cvt_idx t, cvt_idx ip)
{
    if (dt->norm != CVT_NORM_L2) return conflict_linf(dt, t, ip);
    if (dt->cur == dt->ipts || !is_ghost(dt, t)) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        int s = cvt_incircle_filter(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), P(dt, ip));
        if (CVT_PRED_LIKELY(s != 0)) {
            dt->stats.pred.incircle++;
            return s > 0;
        }
    }
    return conflict_slow(dt, t, ip);
}

/* ------------------------------------------------------------------ */
/* point location */

/* Start of the walk in a build: t is a triangle of the fan of the point
 * c inserted last, c at local 2 (every triangle around c is then one of the
 * fan).  Turns around c to the triangle whose angle at c holds the
 * direction to p, with plain floating-point signs: only the starting point
 * depends on them.  The fan of a hull vertex holds ghosts, whose NaN
 * coordinates (see insert_all) stop the turn.  *inside = 1 when the signs
 * at the last triangle are certain by the error bound of
 * cvt_orient2d_filter (the same products: orient2d(b, p, c) and
 * orient2d(a, p, c)) and c is its local 2: p then lies strictly inside its
 * two edges through c. */
static cvt_idx turn_to(const cvt_dt *dt, cvt_idx t, const double *p, int *inside)
{
    cvt_idx ic = dt->tri_v[3 * (size_t)t + 2];
    const double *c = P(dt, ic);
    double dx = p[0] - c[0], dy = p[1] - c[1];
    *inside = 0;
    for (int s = 0; s < 12; s++) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        const double *a = P(dt, v[0]), *b = P(dt, v[1]);
        double lb = (b[0] - c[0]) * dy, rb = (b[1] - c[1]) * dx;
        if (lb - rb > 0) { /* left of c -> b */
            t = dt->tri_adj[3 * (size_t)t];
            continue;
        }
        double la = (a[0] - c[0]) * dy, ra = (a[1] - c[1]) * dx;
        if (la - ra < 0) { /* right of c -> a */
            t = dt->tri_adj[3 * (size_t)t + 1];
            continue;
        }
        double pb = fabs(lb) + fabs(rb), pa = fabs(la) + fabs(ra);
        *inside = v[2] == ic && rb - lb > CVT_ORIENT_ERR * pb && la - ra > CVT_ORIENT_ERR * pa &&
                  pb >= 0x1p-1010 && pa >= 0x1p-1010;
        break;
    }
    return t;
}

/* Finds a triangle that contains p (closed) or, when p is outside the hull,
 * a ghost triangle in conflict with it.  Returns CVT_NONE only on an
 * internal failure. */
static cvt_idx locate(cvt_dt *dt, cvt_idx start, cvt_idx ip, uint32_t *rnd,
                      int *zero)
{
    *zero = -1;
    const double *p = P(dt, ip);
    const cvt_idx inf = CVT_DT_INF(dt);
    cvt_idx t = start;
    if (is_ghost(dt, t)) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        int k = v[0] == inf ? 0 : v[1] == inf ? 1 : 2;
        t = dt->tri_adj[3 * (size_t)t + k];
    }
    cvt_idx prev = CVT_NONE;
    size_t limit = 4 * (dt->n_tri + dt->n_ghost) + 64;
    for (size_t steps = 0; steps < limit; steps++) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        const cvt_idx *adj = dt->tri_adj + 3 * (size_t)t;
        *rnd = *rnd * 1103515245u + 12345u;
        int i = (int)(((*rnd >> 16) * 3u) >> 16); /* uniform in 0..2 */
        int moved = 0, z = 0;
        for (int j = 0; j < 3; j++, i = NXT(i)) {
            cvt_idx nb = adj[i];
            if (nb == prev) continue; /* p is strictly on this side of it */
            int o = orient_c(P(dt, v[NXT(i)]), P(dt, v[PRV(i)]), p, &dt->stats.pred);
            if (o < 0) {
                prev = t;
                t = nb;
                moved = 1;
                break;
            }
            z |= (o == 0) << i;
        }
        dt->stats.walk_steps++;
        if (!moved) {
            *zero = z;
            return t;
        }
        if (is_ghost(dt, t)) return t; /* p is outside the hull edge crossed */
    }
    /* The walk did not settle (possible only on a badly shaped, non-L2
     * triangulation): scan every triangle. */
    size_t nt = dt->n_tri + dt->n_ghost;
    for (cvt_idx s = 0; s < nt; s++) {
        if (dt->tri_v[3 * (size_t)s] == DEAD) continue; /* see kill_tri */
        if (is_ghost(dt, s)) {
            if (conflict(dt, s, ip)) return s;
            continue;
        }
        const cvt_idx *v = dt->tri_v + 3 * (size_t)s;
        if (cvt_orient2d(P(dt, v[0]), P(dt, v[1]), p, &dt->stats.pred) >= 0 &&
            cvt_orient2d(P(dt, v[1]), P(dt, v[2]), p, &dt->stats.pred) >= 0 &&
            cvt_orient2d(P(dt, v[2]), P(dt, v[0]), p, &dt->stats.pred) >= 0)
            return s;
    }
    (void)inf;
    return CVT_NONE;
}

/* ------------------------------------------------------------------ */
/* cavity */

/* Cavity membership: while a point is inserted, each triangle of its cavity
 * carries MARK in tri_v[3t] (vertex indices stay below 2^31, see validate).
 * The fan overwrites every cavity slot, which clears the marks.  The
 * triangle across a cavity edge is read anyway for its conflict test, so the
 * mark costs no memory access of its own (a separate mark array did: one
 * more cache line per triangle looked at).  A triangle outside the cavity
 * that touches it along two edges is simply tested twice, with the same
 * answer. */
#define MARK 0x80000000u

static inline void set_mark(cvt_dt *dt, cvt_idx t) { dt->tri_v[3 * (size_t)t] |= MARK; }
static inline void clear_mark(cvt_dt *dt, cvt_idx t) { dt->tri_v[3 * (size_t)t] &= ~MARK; }
static inline int marked(const cvt_dt *dt, cvt_idx t) { return dt->tri_v[3 * (size_t)t] >> 31; }

/* Index in triangle `nb` of the vertex opposite its edge shared with t. */
static int back_index(const cvt_dt *dt, cvt_idx nb, cvt_idx t)
{
    const cvt_idx *a = dt->tri_adj + 3 * (size_t)nb;
    return a[0] == t ? 0 : a[1] == t ? 1 : 2;
}

/* Collects the boundary of the cavity cav[0..k) into bnd. */
static size_t cavity_boundary(cvt_dt *dt, const cvt_idx *cav, size_t k,
                              bedge *bnd)
{
    size_t m = 0;
    for (size_t c = 0; c < k; c++) {
        cvt_idx t = cav[c];
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        const cvt_idx *adj = dt->tri_adj + 3 * (size_t)t;
        for (int i = 0; i < 3; i++) {
            cvt_idx nb = adj[i];
            if (marked(dt, nb)) continue;
            bnd[m].u = v[NXT(i)] & ~MARK;
            bnd[m].v = v[PRV(i)] & ~MARK;
            bnd[m].outer = nb;
            bnd[m].oe = (cvt_idx)back_index(dt, nb, t);
            m++;
        }
    }
    return m;
}

/* While shrink_cavity runs, bit 31 of a boundary edge's oe says that p was
 * found to see the edge from inside (it stays so: the edge and p do not
 * change); the edges that go and come (drop_from_boundary) move with their
 * flag or come without one. */
#define BND_SEEN 0x80000000u

/* For the large cavities of shrink_cavity, where looking a triangle up
 * in the cavity list and an edge up in the boundary, both by a linear
 * scan, made shrinking quadratic (on 2e5 points on ten vertical lines,
 * about 1900 cavities of 740 triangles on average, each shrunk about 450
 * times: a third of the insertion), an index in dt->bnd after the room
 * for 3k + 4 edges: an open-addressed table from each cavity triangle to
 * its place in cav and the places in bnd of its boundary edges (by local
 * edge index).  It only finds what the scans found; the order of work is
 * unchanged. */
enum { SHRINK_INDEX_MIN = 32, SHRINK_ENTRY = 5 }; /* key, place in cav, 3 edges */

typedef struct shrink_index {
    cvt_idx *tab;
    size_t mask;
} shrink_index;

/* The table's size for a cavity of k triangles: a power of two at least
 * 2k entries, 0 below SHRINK_INDEX_MIN; in boundary edges' room (4 words). */
static size_t shrink_index_slots(size_t k)
{
    if (k < SHRINK_INDEX_MIN) return 0;
    size_t h = 64;
    while (h < 2 * k) h *= 2;
    return h;
}

static cvt_idx *shrink_entry(const shrink_index *ix, cvt_idx t)
{
    size_t h = ((size_t)t * 2654435761u) & ix->mask;
    for (;;) {
        cvt_idx *e = ix->tab + SHRINK_ENTRY * h;
        if (e[0] == t || e[0] == CVT_NONE) {
            e[0] = t;
            return e;
        }
        h = (h + 1) & ix->mask;
    }
}

/* Notes that bnd[e] is the edge of the cavity triangle behind it (the one
 * across from its outer triangle). */
static void shrink_note_edge(const cvt_dt *dt, const shrink_index *ix, const bedge *bnd, size_t e)
{
    cvt_idx outer = bnd[e].outer;
    cvt_idx in = dt->tri_adj[3 * (size_t)outer + (bnd[e].oe & 3u)];
    shrink_entry(ix, in)[2 + back_index(dt, in, outer)] = (cvt_idx)e;
}

/* While shrink_cavity runs, bit 31 of a boundary edge's oe says that p was
 * found to see the edge from inside (it stays so: the edge and p do not
 * change); the edges that go and come (drop_from_boundary) move with their
 * flag or come without one. */
#define BND_SEEN 0x80000000u

/* L-inf only: triangle t has just left the cavity (its mark cleared); the
 * boundary bnd[0..*m) loses t's edges to triangles outside and gains the
 * edges of the cavity triangles next to t, seen from their side.  There is
 * room: the boundary of a cavity of k triangles has at most 3k edges.
 * Returns the lowest place in bnd it wrote, or *m on return if none.  ix:
 * the index, or NULL. */
static size_t drop_from_boundary(cvt_dt *dt, cvt_idx t, bedge *bnd, size_t *m,
                                 const shrink_index *ix)
{
    const cvt_idx *adj = dt->tri_adj + 3 * (size_t)t;
    size_t low = SIZE_MAX;
    for (int j = 0; j < 3; j++) {
        cvt_idx nb = adj[j];
        if (marked(dt, nb)) {
            int jj = back_index(dt, nb, t);
            const cvt_idx *w = dt->tri_v + 3 * (size_t)nb;
            bnd[*m].u = w[NXT(jj)] & ~MARK;
            bnd[*m].v = w[PRV(jj)] & ~MARK;
            bnd[*m].outer = t;
            bnd[*m].oe = (cvt_idx)j;
            if (ix) shrink_entry(ix, nb)[2 + jj] = (cvt_idx)*m;
            low = *m < low ? *m : low;
            (*m)++;
            continue;
        }
        /* the edge between t and nb, seen from nb (the first such one) */
        size_t e = *m;
        if (ix) {
            e = shrink_entry(ix, t)[2 + j];
        } else {
            for (e = 0; e < *m; e++)
                if (bnd[e].outer == nb &&
                    dt->tri_adj[3 * (size_t)nb + (bnd[e].oe & ~BND_SEEN)] == t)
                    break;
        }
        if (e < *m) {
            bnd[e] = bnd[--*m];
            if (e < *m) {
                if (ix) shrink_note_edge(dt, ix, bnd, e);
                low = e < low ? e : low;
            }
        }
    }
    return low < *m ? low : *m;
}

/* L-inf only: shrinks the cavity until p sees every boundary edge from inside
 * and the cavity is a disk whose vertices all lie on its boundary.  cav[0] is
 * the located triangle (it contains p) and always stays; `keep` more
 * triangles at cav[1..keep] contain p too (p on their common edge).
 * Ghosts in the cavity join the kept ones.  The triangles that go and still
 * hold p strictly are noted in held (see note_held).  On entry bnd[0..*m) holds the
 * boundary as the search met it; it is kept up to date as triangles go.
 * Returns the new cavity size; *m the boundary size. */
/* L-inf only: triangle t leaves the cavity; when it holds p strictly inside
 * its conflict region (cvt_insquare_strict) it is noted in held[0..*nh),
 * LINF_HELD at most, for linf_held_flips after the insertion. */
enum { LINF_HELD = 32 };
static void note_held(cvt_dt *dt, cvt_idx t, const double *p, cvt_idx *held, size_t *nh)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    cvt_idx a = v[0] & ~MARK;
    if (*nh == LINF_HELD || a == inf || v[1] == inf || v[2] == inf) return;
    if (cvt_insquare_strict(P(dt, a), P(dt, v[1]), P(dt, v[2]), p) > 0) held[(*nh)++] = t;
}

static size_t shrink_cavity(cvt_dt *dt, cvt_idx ip, cvt_idx *cav, size_t k,
                            size_t keep, bedge *bnd, size_t *m, cvt_idx *held,
                            size_t *nh)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    const double *p = P(dt, ip);
    /* The common case first, without a branch an edge: a cavity of k
     * triangles with k + 2 boundary edges, none through the infinite vertex
     * (then no ghost is in the cavity: the ghosts in a cavity are a chain
     * around the infinite vertex, and p cannot see every hull edge), each
     * certainly seen from inside by the orientation filter.  That is the
     * cavity kept below, after the same tests, without the exact
     * fallback. */
    if (*m == k + 2) {
        int bad = 0;
        for (size_t e = 0; e < *m; e++) {
            cvt_idx u = bnd[e].u, v = bnd[e].v;
            if (u == inf || v == inf) { /* rare; P(inf) may not be readable */
                bad = 1;
                break;
            }
            bad |= cvt_orient2d_filter(P(dt, u), P(dt, v), p) <= 0;
        }
        dt->stats.pred.orient += *m;
        if (!bad) return k;
    }
    /* Ghosts in the cavity stay, whatever else goes: which ghosts conflict
     * is decided by exact visibility of their hull edge, the same in both
     * norms, and dropping one would leave a hull edge that p sees, i.e. a
     * reflex hull (see test_fuzz, tests/data/issue3_linf_hull.xy).  (The
     * order of cav and of bnd does not matter below.) */
    for (size_t c = keep + 1; c < k; c++) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)cav[c];
        if ((v[0] & ~MARK) == inf || v[1] == inf || v[2] == inf) {
            cvt_idx s = cav[keep + 1];
            cav[keep + 1] = cav[c];
            cav[c] = s;
            keep++;
        }
    }
    int all_seen = 0; /* p sees every finite edge of bnd */
    int ghost_edge = 0; /* and some edge of bnd is not finite */
    /* the index, for a large cavity (insert_point made room for it) */
    shrink_index ixs, *ix = NULL;
    size_t slots = shrink_index_slots(k);
    if (slots) {
        ixs.tab = (cvt_idx *)(void *)(bnd + 3 * k + 4);
        ixs.mask = slots - 1;
        ix = &ixs;
        for (size_t q = 0; q < SHRINK_ENTRY * slots; q++) ixs.tab[q] = CVT_NONE;
        for (size_t c = 0; c < k; c++) shrink_entry(ix, cav[c])[1] = (cvt_idx)c;
        for (size_t e = 0; e < *m; e++) shrink_note_edge(dt, ix, bnd, e);
    }
    /* Each pass takes out the cavity triangle behind the first hidden edge
     * of bnd.  An edge seen from inside carries BND_SEEN, so that it is not
     * tested again (with points on lines, cavities are shrunk about 8
     * times a point, and testing every edge at every pass was a third of
     * the insertion), and a pass starts at the lowest place that changed
     * since the last one (`from`): the edges before it are seen or
     * infinite, as they were.  The passes are the same as when each one
     * tested the edges from the first. */
    size_t from = 0;
    for (;;) {
        int removed = 0, hidden = 0;
        size_t e = from;
        for (; e < *m; e++) {
            if (bnd[e].oe & BND_SEEN) continue;
            if (bnd[e].u == inf || bnd[e].v == inf) continue;
            if (orient_c(P(dt, bnd[e].u), P(dt, bnd[e].v), p, &dt->stats.pred) > 0) {
                bnd[e].oe |= BND_SEEN;
                continue;
            }
            hidden = 1;
            /* the cavity triangle behind this edge goes */
            cvt_idx t = dt->tri_adj[3 * (size_t)bnd[e].outer + bnd[e].oe];
            size_t c = keep + 1;
            if (ix) {
                c = shrink_entry(ix, t)[1];
                c = c > keep ? c : k;
            } else {
                while (c < k && cav[c] != t) c++;
            }
            if (c >= k) break; /* a kept triangle: give up below */
            clear_mark(dt, t);
            cav[c] = cav[--k];
            if (ix && c < k) shrink_entry(ix, cav[c])[1] = (cvt_idx)c;
            removed = 1;
            note_held(dt, t, p, held, nh);
            size_t low = drop_from_boundary(dt, t, bnd, m, ix);
            from = low < e ? low : e;
            break;
        }
        if (!removed) {
            all_seen = !hidden;
            break;
        }
        dt->stats.cavity_shrinks++;
    }
    for (size_t e = 0; e < *m; e++) {
        bnd[e].oe &= ~BND_SEEN;
        ghost_edge |= bnd[e].u == inf || bnd[e].v == inf;
    }
    /* A disk with every vertex on the boundary has k + 2 boundary edges and
     * each boundary vertex starts exactly one of them.  When p sees every
     * edge (all finite) the second part holds by itself: the boundary is a
     * union of closed walks, each turning around p a positive number of
     * times (every edge turns positively about p), and together exactly
     * once (p is inside), so it is one closed walk without a repeated vertex
     * (a repeated vertex would split it into two), and then m = k + 2 leaves
     * no vertex inside. */
    if (all_seen && !ghost_edge && *m == k + 2) return k;
    int ok = (*m == k + 2);
    for (size_t e = 0; ok && e < *m; e++) dt->first_of[bnd[e].u] = CVT_NONE;
    for (size_t e = 0; ok && e < *m; e++) {
        if (dt->first_of[bnd[e].u] != CVT_NONE) ok = 0;
        dt->first_of[bnd[e].u] = (cvt_idx)e;
    }
    for (size_t e = 0; ok && !all_seen && e < *m; e++) {
        if (bnd[e].u == inf || bnd[e].v == inf) continue;
        if (orient_c(P(dt, bnd[e].u), P(dt, bnd[e].v), p, &dt->stats.pred) <= 0)
            ok = 0;
    }
    if (ok) return k;
    /* fall back to the triangles that contain p: always a valid fan */
    for (size_t c = keep + 1; c < k; c++) {
        clear_mark(dt, cav[c]);
        note_held(dt, cav[c], p, held, nh);
    }
    k = keep + 1;
    *m = cavity_boundary(dt, cav, k, bnd);
    dt->stats.cavity_shrinks++;
    return k;
}

/* Dead triangle slots (left by vertex removal in a rebuild): tri_v[3t] is
 * DEAD and tri_v[3t + 1] links to the next one. */
static void kill_tri(cvt_dt *dt, cvt_idx t)
{
    dt->tri_v[3 * (size_t)t] = DEAD;
    dt->tri_v[3 * (size_t)t + 1] = dt->free_head;
    dt->free_head = t;
    dt->n_free++;
}

static cvt_idx pop_free(cvt_dt *dt)
{
    cvt_idx t = dt->free_head;
    dt->free_head = dt->tri_v[3 * (size_t)t + 1];
    dt->n_free--;
    return t;
}

static cvt_status reserve_bnd(cvt_dt *dt, size_t m)
{
    if (4 * m <= dt->cap_bnd) return CVT_OK;
    return cvt_grow(dt->alloc, (void **)&dt->bnd, &dt->cap_bnd, 8 * m + 64, sizeof(cvt_idx));
}

/* The search over neighbours of insert_point, written out: the
 * structure's pointers and counters in locals (stores into the triangle
 * arrays would otherwise make the compiler reload them at every step), the
 * three edges of a triangle unrolled, and room on the stacks checked once a
 * triangle.  st[0..*k) holds the located triangle(s), marked; on return
 * st[0..*k) is the cavity and bnd[0..*m) its boundary, in the order
 * cavity_boundary gives (cavity in order, edges 0..2). */
#if defined(__GNUC__) || defined(__clang__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#define FLATTEN __attribute__((flatten))
#else
#define ALWAYS_INLINE inline
#define FLATTEN
#endif

/* linf: the in-square test, else incircle.  nan_inf (L2 only): the points
 * are the insertion copy, where a ghost fails the filter (NaN, see
 * conflict) and needs no test of its own; in L-inf ghosts are told apart by
 * index (see conflict_linf).  Both constants, so that each case gets its
 * own copy.  A test the filter leaves open goes to conflict_slow (L2) or
 * conflict_linf, which count their own predicate calls. */
static ALWAYS_INLINE cvt_status cavity_search_(cvt_dt *dt, cvt_idx ip, size_t *pk,
                                               size_t *pm, const int nan_inf,
                                               const int linf)
{
    cvt_idx *tv = dt->tri_v;
    const cvt_idx *ta = dt->tri_adj;
    const double *cur = dt->cur;
    const cvt_idx inf = CVT_DT_INF(dt);
    const double *p = cur + 2 * (size_t)ip;
    cvt_idx *st = dt->stack;
    bedge *bnd = (bedge *)(void *)dt->bnd;
    size_t k = *pk, m = 0, k0 = k;
    uint64_t n_slow = 0; /* tests the filter left to the slow path */
    for (size_t top = 0; top < k; top++) {
        if (k + 4 >= dt->cap_stack) {
            CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
            st = dt->stack;
        }
        if (4 * (m + 3) > dt->cap_bnd) {
            CVT_TRY(reserve_bnd(dt, 2 * m + 16));
            bnd = (bedge *)(void *)dt->bnd;
        }
        cvt_idx t = st[top];
        const cvt_idx *adj = ta + 3 * (size_t)t;
        cvt_idx v0 = tv[3 * (size_t)t] & ~MARK, v1 = tv[3 * (size_t)t + 1],
                v2 = tv[3 * (size_t)t + 2];
        /* edge i of t runs from a to b */
#define CAVITY_EDGE(i, a, b)                                                          \
    do {                                                                              \
        cvt_idx nb = adj[i];                                                          \
        cvt_idx *w = tv + 3 * (size_t)nb;                                             \
        cvt_idx w0 = w[0];                                                            \
        if (w0 & MARK) break;                                                         \
        int s = 0;                                                                    \
        if ((nan_inf && !linf) || (w0 != inf && w[1] != inf && w[2] != inf)) {        \
            const double *pa = cur + 2 * (size_t)w0, *pb = cur + 2 * (size_t)w[1],    \
                         *pc = cur + 2 * (size_t)w[2];                                \
            s = linf ? cvt_insquare_filter(pa, pb, pc, p)                             \
                     : cvt_incircle_filter(pa, pb, pc, p);                            \
            if (linf && CVT_PRED_UNLIKELY(shares_coord(pa, pb, pc)) && s < 0) s = 0;  \
        }                                                                             \
        if (CVT_PRED_UNLIKELY(s == 0)) {                                              \
            n_slow++;                                                                 \
            int slow = linf ? conflict_linf(dt, nb, ip) : conflict_slow(dt, nb, ip);  \
            s = slow ? 1 : -1;                                                        \
        }                                                                             \
        /* both outcomes written, one kept: the answer is a coin toss for   \
         * the branch predictor */                                                    \
        cvt_idx c = (cvt_idx)(s > 0);                                                 \
        w[0] = w0 | (c << 31);                                                        \
        st[k] = nb;                                                                   \
        k += c;                                                                       \
        const cvt_idx *na = ta + 3 * (size_t)nb;                                      \
        bnd[m].u = (a);                                                               \
        bnd[m].v = (b);                                                               \
        bnd[m].outer = nb;                                                            \
        bnd[m].oe = (cvt_idx)(na[1] == t) + 2 * (cvt_idx)(na[2] == t);                \
        m += 1 - c;                                                                   \
    } while (0)
        CAVITY_EDGE(0, v1, v2);
        CAVITY_EDGE(1, v2, v0);
        CAVITY_EDGE(2, v0, v1);
#undef CAVITY_EDGE
    }
    /* every test pushed a triangle or recorded an edge */
    if (linf)
        dt->stats.pred.insquare += (k - k0) + m - n_slow;
    else
        dt->stats.pred.incircle += (k - k0) + m - n_slow;
    *pk = k;
    *pm = m;
    return CVT_OK;
}

static cvt_status cavity_l2(cvt_dt *dt, cvt_idx ip, size_t *pk, size_t *pm)
{
    if (dt->cur == dt->ipts) return cavity_search_(dt, ip, pk, pm, 1, 0);
    return cavity_search_(dt, ip, pk, pm, 0, 0);
}

/* flattened: the in-square filter is too large for the compiler to inline
 * on its own, and a call a test costs a fifth of the search */
static FLATTEN cvt_status cavity_linf(cvt_dt *dt, cvt_idx ip, size_t *pk, size_t *pm)
{
    return cavity_search_(dt, ip, pk, pm, 0, 1);
}

static void flip(cvt_dt *dt, cvt_idx t, int i);

/* Turns triangle t's local numbering by one (vertex 1 to local 0). */
static inline void rotate_tri(cvt_dt *dt, cvt_idx t)
{
    cvt_idx *v = dt->tri_v + 3 * (size_t)t, *a = dt->tri_adj + 3 * (size_t)t;
    cvt_idx v0 = v[0], a0 = a[0];
    v[0] = v[1], v[1] = v[2], v[2] = v0;
    a[0] = a[1], a[1] = a[2], a[2] = a0;
}

/* L-inf only, after a cavity was shrunk: the triangles shrinking left out
 * (or all but the ones containing p, in its fallback) may still hold p
 * strictly inside their conflict region, and stay in the triangulation
 * as bad triangles that no later insertion takes away (on ten vertical
 * lines, the seeds of the sheared strips and fans that linf_settle is
 * left with).  Lawson flips from p's fan repair those next to it: the
 * edge opposite p of a fan triangle (u, v, p) is flipped when the finite
 * triangle across holds p strictly (cvt_insquare_strict: no tie rule, so
 * no flip is ever traded back) and the quadrilateral is strictly convex;
 * the two new triangles, p at local 2 again, are looked at in turn.  The
 * new triangles are dt->stack[0..m); at most LINF_INS_FLIPS flips. */
enum { LINF_INS_FLIPS = 64 };
static cvt_status linf_insert_flips(cvt_dt *dt, cvt_idx ip, size_t m)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    const double *p = P(dt, ip);
    size_t top = m;
    cvt_idx *st = dt->stack;
    int left = LINF_INS_FLIPS;
    while (top && left) {
        cvt_idx t = st[--top];
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        if (v[2] != ip || v[0] == inf || v[1] == inf) continue;
        cvt_idx n = dt->tri_adj[3 * (size_t)t + 2];
        const cvt_idx *w = dt->tri_v + 3 * (size_t)n;
        if (w[0] == inf || w[1] == inf || w[2] == inf) continue;
        cvt_idx d = w[back_index(dt, n, t)];
        if (cvt_insquare_strict(P(dt, w[0]), P(dt, w[1]), P(dt, w[2]), p) <= 0) continue;
        if (cvt_orient2d(p, P(dt, v[0]), P(dt, d), &dt->stats.pred) <= 0 ||
            cvt_orient2d(p, P(dt, d), P(dt, v[1]), &dt->stats.pred) <= 0)
            continue;
        flip(dt, t, 2); /* t = (p, u, d), n = (p, d, v) */
        dt->stats.flips++;
        left--;
        rotate_tri(dt, t);
        rotate_tri(dt, n);
        if (top + 2 > dt->cap_stack) {
            CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
            st = dt->stack;
        }
        st[top++] = t;
        st[top++] = n;
    }
    return CVT_OK;
}

/* L-inf only, after the insertion: the triangles shrinking left out that
 * held p strictly (held[0..nh)) are mostly not next to p's fan, so
 * linf_insert_flips does not reach them (on 2e5 points on ten vertical
 * lines, about 70 of 25684), and each is the seed of a sheared strip or
 * fan that the settling pass cannot always undo.  For each that is still
 * there and still holds p strictly, Lawson flips from its edges on the
 * exact strict test: an edge goes when the vertex across lies strictly
 * inside the region of the triangle on this side and the quadrilateral is
 * strictly convex; the outer edges of the two new triangles are looked at
 * in turn.  LINF_INS_FLIPS flips at most an insertion.  On the ten lines
 * at 1e5 points (seed 2) 2013 bad triangles go to 0, at 2e5 (seeds 1 and
 * 2) 3097 and 4022 to 0. */
static cvt_status linf_held_flips(cvt_dt *dt, cvt_idx ip, const cvt_idx *held, size_t nh)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    const double *p = P(dt, ip);
    int left = LINF_INS_FLIPS;
    for (size_t h = 0; h < nh && left; h++) {
        cvt_idx t0 = held[h];
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t0;
        if (v[0] == DEAD || v[0] == inf || v[1] == inf || v[2] == inf || v[0] == ip ||
            v[1] == ip || v[2] == ip)
            continue;
        if (cvt_insquare_strict(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), p) <= 0) continue;
        size_t top = 0;
        if (dt->cap_stack < 64) CVT_TRY(reserve_stack(dt, 64));
        cvt_idx *st = dt->stack;
        for (int i = 0; i < 3; i++) st[top++] = 3 * t0 + (cvt_idx)i;
        while (top && left) {
            cvt_idx code = st[--top];
            cvt_idx t = code / 3;
            int i = (int)(code % 3);
            v = dt->tri_v + 3 * (size_t)t;
            if (v[0] == inf || v[1] == inf || v[2] == inf) continue;
            cvt_idx n = dt->tri_adj[3 * (size_t)t + i];
            const cvt_idx *w = dt->tri_v + 3 * (size_t)n;
            if (w[0] == inf || w[1] == inf || w[2] == inf) continue;
            cvt_idx d = w[back_index(dt, n, t)];
            const double *pa = P(dt, v[i]), *pb = P(dt, v[NXT(i)]), *pc = P(dt, v[PRV(i)]),
                         *pd = P(dt, d);
            if (cvt_insquare_strict(pa, pb, pc, pd) <= 0) continue;
            if (cvt_orient2d(pa, pb, pd, &dt->stats.pred) <= 0 ||
                cvt_orient2d(pa, pd, pc, &dt->stats.pred) <= 0)
                continue;
            flip(dt, t, i); /* t = (a, b, d), n = (a, d, c) */
            dt->stats.flips++;
            left--;
            if (top + 8 > dt->cap_stack) {
                CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
                st = dt->stack;
            }
            st[top++] = 3 * t + 0;
            st[top++] = 3 * t + 2;
            st[top++] = 3 * n + 0;
            st[top++] = 3 * n + 1;
        }
    }
    return CVT_OK;
}

/* Inserts point ip.  *hint: a triangle to start the walk from; receives one
 * of the new triangles. */
static cvt_status insert_point(cvt_dt *dt, cvt_idx ip, cvt_idx *hint,
                               uint32_t *rnd)
{
    int zero = -1;
    cvt_idx start = *hint, t0 = CVT_NONE;
    const double *p = P(dt, ip);
    if (dt->cur == dt->ipts) {
        int inside;
        start = turn_to(dt, start, p, &inside);
        if (inside) {
            /* only the third edge is left to test; p is strictly inside
             * the other two, so only it can hold p (see on_edge below) */
            const cvt_idx *v = dt->tri_v + 3 * (size_t)start;
            dt->stats.walk_steps++;
            int o = cvt_orient2d(P(dt, v[0]), P(dt, v[1]), p, &dt->stats.pred);
            if (o >= 0) {
                t0 = start;
                zero = (o == 0) << 2;
            } else {
                start = dt->tri_adj[3 * (size_t)start + 2];
            }
        }
    }
    if (t0 == CVT_NONE) t0 = locate(dt, start, ip, rnd, &zero);
    CVT_ASSERT(t0 != CVT_NONE);
    if (!is_ghost(dt, t0)) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t0;
        for (int i = 0; i < 3; i++) {
            if (same_point(P(dt, v[i]), p)) {
                dt->dup_of[ip] = dt->dup_of[v[i]];
                dt->stats.n_duplicates++;
                *hint = t0;
                return CVT_OK;
            }
        }
    }

    size_t k = 0, m = 0;
    cvt_idx *st = dt->stack;
    bedge *bnd = (bedge *)(void *)dt->bnd;
    size_t keep = 0;
    cvt_idx held[LINF_HELD];
    size_t nheld = 0;
    /* p on an edge of t0: the triangle across contains p as well; in L-inf
     * it must stay in the cavity whatever shrinking does */
    int on_edge[3] = {0, 0, 0};
    if (dt->norm == CVT_NORM_LINF && !is_ghost(dt, t0)) {
        /* the walk's last step tested these edges (zero < 0: it did not) */
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t0;
        for (int i = 0; i < 3; i++)
            on_edge[i] = zero >= 0 ? (zero >> i) & 1
                                   : cvt_orient2d(P(dt, v[NXT(i)]), P(dt, v[PRV(i)]), p,
                                                  &dt->stats.pred) == 0;
    }
    st[k++] = t0;
    set_mark(dt, t0);
    for (int i = 0; i < 3; i++) {
        cvt_idx nb = dt->tri_adj[3 * (size_t)t0 + i];
        if (on_edge[i] && !marked(dt, nb)) {
            set_mark(dt, nb);
            st[k++] = nb;
            keep++;
        }
    }
    /* search over neighbours; the cavity list doubles as the work list, and
     * the boundary is recorded as it is met */
    size_t shrinks0 = dt->stats.cavity_shrinks;
    if (dt->norm == CVT_NORM_L2)
        CVT_TRY(cavity_l2(dt, ip, &k, &m));
    else
        CVT_TRY(cavity_linf(dt, ip, &k, &m));
    st = dt->stack;
    bnd = (bedge *)(void *)dt->bnd;
    if (dt->norm == CVT_NORM_LINF) {
        /* the edges a shrunk cavity can have, and shrink_cavity's index */
        CVT_TRY(reserve_bnd(dt, 3 * k + 4 + (SHRINK_ENTRY * shrink_index_slots(k) + 3) / 4));
        bnd = (bedge *)(void *)dt->bnd;
        k = shrink_cavity(dt, ip, st, k, keep, bnd, &m, held, &nheld);
    }
    CVT_ASSERT(m >= k && m - k <= 2);

    /* new triangles: reuse the cavity's slots, then free slots (left by
     * vertex removal in a rebuild), then append */
    size_t base = dt->n_tri + dt->n_ghost, appended = 0;
    size_t need = base + (m - k) + (dt->reuse_from ? k : 0); /* at most */
    if (need + 1 > dt->cap_tri) CVT_TRY(reserve_tri(dt, need, 0));
    if (m + 4 >= dt->cap_stack) {
        CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
        st = dt->stack;
    }
    for (size_t e = k; e < m; e++)
        st[e] = dt->n_free ? pop_free(dt) : (cvt_idx)(base + appended++);
    cvt_idx T = 0;
    cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj, *fo = dt->first_of;
    const size_t lo = dt->reuse_from;
    for (size_t e = 0; e < m; e++) {
        T = st[e];
        if (T < lo) {
            /* not reused (see insert_all, which left room for it) */
            tv[3 * (size_t)T] = DEAD;
            st[e] = T = (cvt_idx)(base + appended++);
        }
        cvt_idx *v = tv + 3 * (size_t)T;
        v[0] = bnd[e].u;
        v[1] = bnd[e].v;
        v[2] = ip;
        ta[3 * (size_t)T + 2] = bnd[e].outer;
        ta[3 * (size_t)bnd[e].outer + bnd[e].oe] = T;
        fo[bnd[e].u] = T;
    }
    for (size_t e = 0; e < m; e++) {
        cvt_idx U = st[e];
        cvt_idx N = fo[bnd[e].v];
        ta[3 * (size_t)U + 0] = N;
        ta[3 * (size_t)N + 1] = U;
    }
    /* triangle totals: the split into finite and ghost is settled at the end
     * of the build; keep the sum right meanwhile */
    dt->n_tri += appended;
    if (dt->keep_hints) {
        /* every vertex whose hint was a cavity slot is on the fan */
        for (size_t e = 0; e < m; e++) {
            const cvt_idx *v = dt->tri_v + 3 * (size_t)st[e];
            dt->vert_tri[v[0]] = dt->vert_tri[v[1]] = dt->vert_tri[v[2]] = st[e];
            if (v[0] == CVT_DT_INF(dt) || v[1] == CVT_DT_INF(dt)) dt->hull_touched = 1;
        }
    }
    if (dt->norm == CVT_NORM_LINF && dt->stats.cavity_shrinks != shrinks0)
        CVT_TRY(linf_insert_flips(dt, ip, m));
    if (nheld) CVT_TRY(linf_held_flips(dt, ip, held, nheld));
    *hint = T;
    return CVT_OK;
}

/* ------------------------------------------------------------------ */
/* build */

/* Moves triangle src into slot dst (dst unused), fixing neighbours'
 * back-pointers and vertex hints. */
static void move_tri(cvt_dt *dt, cvt_idx src, cvt_idx dst)
{
    memcpy(dt->tri_v + 3 * (size_t)dst, dt->tri_v + 3 * (size_t)src, 3 * sizeof(cvt_idx));
    memcpy(dt->tri_adj + 3 * (size_t)dst, dt->tri_adj + 3 * (size_t)src,
           3 * sizeof(cvt_idx));
    for (int i = 0; i < 3; i++) {
        cvt_idx nb = dt->tri_adj[3 * (size_t)dst + i];
        cvt_idx *na = dt->tri_adj + 3 * (size_t)nb;
        for (int j = 0; j < 3; j++)
            if (na[j] == src) na[j] = dst;
        dt->vert_tri[dt->tri_v[3 * (size_t)dst + i]] = dst;
    }
}

/* Puts finite triangles first and ghosts last, each ghost rotated so its
 * infinite vertex is local vertex 2; sets n_tri and n_ghost. */
static void compact(cvt_dt *dt, int hints)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    size_t total = dt->n_tri + dt->n_ghost;
    cvt_idx spare = (cvt_idx)total; /* reserve_tri keeps one spare slot */
    size_t i = 0, j = total;
    for (;;) {
        while (i < j && !is_ghost(dt, (cvt_idx)i)) i++;
        while (j > i && is_ghost(dt, (cvt_idx)(j - 1))) j--;
        if (i >= j) break;
        /* slot i is a ghost, slot j-1 finite: swap them */
        move_tri(dt, (cvt_idx)i, spare);
        move_tri(dt, (cvt_idx)(j - 1), (cvt_idx)i);
        move_tri(dt, spare, (cvt_idx)(j - 1));
        i++;
        j--;
    }
    size_t nf = 0;
    while (nf < total && !is_ghost(dt, (cvt_idx)nf)) nf++;
    for (size_t t = nf; t < total; t++) {
        cvt_idx *v = dt->tri_v + 3 * t, *a = dt->tri_adj + 3 * t;
        while (v[2] != inf) {
            cvt_idx v0 = v[0], a0 = a[0];
            v[0] = v[1], v[1] = v[2], v[2] = v0;
            a[0] = a[1], a[1] = a[2], a[2] = a0;
        }
    }
    dt->n_tri = nf;
    dt->n_ghost = total - nf;
    /* vertex hints: prefer a finite triangle (a fan walk starting there
     * needs no special case for the first step) */
    for (size_t t = total; hints && t-- > 0;) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        for (int q = 0; q < 3; q++) dt->vert_tri[v[q]] = (cvt_idx)t;
    }
}

/* Makes the first triangle from three non-collinear points, taken in
 * insertion order (internal ids), and its three ghosts.  Returns the ids
 * used, or CVT_ERR_DEGENERATE. */
static cvt_status seed(cvt_dt *dt, size_t n, size_t used[3])
{
    const cvt_idx inf = CVT_DT_INF(dt);
    cvt_idx a = 0;
    size_t j1 = 1;
    while (j1 < n && same_point(P(dt, (cvt_idx)j1), P(dt, a))) j1++;
    if (j1 == n) return CVT_ERR_DEGENERATE;
    cvt_idx b = (cvt_idx)j1;
    size_t j2 = j1 + 1;
    int o = 0;
    for (; j2 < n; j2++) {
        o = cvt_orient2d(P(dt, a), P(dt, b), P(dt, (cvt_idx)j2), &dt->stats.pred);
        if (o != 0) break;
    }
    if (j2 == n) return CVT_ERR_DEGENERATE;
    cvt_idx c = (cvt_idx)j2;
    if (o < 0) {
        cvt_idx s = b;
        b = c;
        c = s;
    }
    used[0] = 0, used[1] = j1, used[2] = j2;
    CVT_TRY(reserve_tri(dt, 4, 1));
    /* T0 = (a, b, c); ghosts across its edges: G0 = (c, b, inf) across bc,
     * G1 = (a, c, inf) across ca, G2 = (b, a, inf) across ab */
    cvt_idx tv[12] = {a, b, c, c, b, inf, a, c, inf, b, a, inf};
    cvt_idx ta[12] = {1, 2, 3, 3, 2, 0, 1, 3, 0, 2, 1, 0};
    memcpy(dt->tri_v, tv, sizeof tv);
    memcpy(dt->tri_adj, ta, sizeof ta);
    dt->n_tri = 4;
    dt->n_ghost = 0;
    return CVT_OK;
}

static cvt_status validate(const double *xy, size_t n, double box[4])
{
    if (n < 3 || n >= (size_t)INT32_MAX) return CVT_ERR_INPUT;
    double x0 = xy[0], y0 = xy[1], x1 = x0, y1 = y0, tiny = INFINITY;
    for (size_t i = 0; i < n; i++) {
        double x = xy[2 * i], y = xy[2 * i + 1];
        if (!isfinite(x) || !isfinite(y)) return CVT_ERR_INPUT;
        if (x < x0) x0 = x;
        if (x > x1) x1 = x;
        if (y < y0) y0 = y;
        if (y > y1) y1 = y;
        double ax = fabs(x), ay = fabs(y); /* the smallest nonzero magnitude */
        if (ax != 0 && ax < tiny) tiny = ax;
        if (ay != 0 && ay < tiny) tiny = ay;
    }
    /* The exact predicates stay exact while the differences they see span
     * at most ~2^500 (cvt_pred.c): beyond that, products underflow.  A
     * nonzero coordinate 2^400 times smaller than the largest one (say 1e-300
     * next to 1) is therefore refused rather than triangulated wrongly. */
    double big = fmax(fmax(fabs(x0), fabs(x1)), fmax(fabs(y0), fabs(y1)));
    if (tiny < ldexp(big, -400)) return CVT_ERR_INPUT;
    box[0] = x0, box[1] = y0, box[2] = x1, box[3] = y1;
    return CVT_OK;
}

static cvt_status linf_flips(cvt_dt *dt, int fresh);

/* Back from insertion numbering to the caller's: vertex ids in the
 * triangles, the duplicate map, and one triangle per vertex. */
static void to_caller_ids(cvt_dt *dt)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    size_t n = dt->n_points, total = dt->n_tri + dt->n_ghost;
    const cvt_idx *ord = dt->order;
    for (size_t q = 0; q < 3 * total; q++) {
        cvt_idx v = dt->tri_v[q];
        if (v != inf) dt->tri_v[q] = ord[v];
    }
    cvt_idx *tmp = dt->first_of; /* free once insertion is over */
    memcpy(tmp, dt->dup_of, n * sizeof *tmp);
    for (size_t k = 0; k < n; k++) dt->dup_of[ord[k]] = ord[tmp[k]];
    for (size_t i = 0; i <= n; i++) dt->vert_tri[i] = CVT_NONE;
    for (size_t t = total; t-- > 0;) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        dt->vert_tri[v[0]] = dt->vert_tri[v[1]] = dt->vert_tri[v[2]] = (cvt_idx)t;
    }
    dt->cur = dt->xy;
    dt->ids = NULL;
}

/* Moves the triangle in slot src to the free slot dst and points its
 * neighbours there (vertex hints are not kept during a build). */
static void shift_tri(cvt_dt *dt, size_t src, size_t dst)
{
    cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    for (int i = 0; i < 3; i++) {
        tv[3 * dst + i] = tv[3 * src + i];
        cvt_idx nb = ta[3 * dst + i] = ta[3 * src + i];
        cvt_idx *na = ta + 3 * (size_t)nb;
        int j = na[0] == src ? 0 : na[1] == src ? 1 : 2;
        na[j] = (cvt_idx)dst;
    }
}

/* The triangles of the rounds before the last one lie in slots
 * [0, reuse_from), which the last round did not reuse (see insert_all).
 * The few of them that are left move to the front, and the gap after them
 * is filled with the last triangles made, as one block, which keeps them
 * side by side. */
static cvt_status close_gap(cvt_dt *dt)
{
    size_t lo = dt->reuse_from, total = dt->n_tri + dt->n_ghost, j = 0;
    for (size_t s = 0; s < lo; s++) {
        if (dt->tri_v[3 * s] == DEAD) continue;
        if (s != j) shift_tri(dt, s, j);
        j++;
    }
    /* the block [src, total) goes to [j, lo), which holds only dead slots;
     * links inside it are translated, and the few triangles beside it
     * are pointed to the new slots */
    size_t gap = lo - j, src = total - gap;
    CVT_ASSERT(src >= lo);
    cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj, delta = (cvt_idx)(src - j);
    for (size_t q = 0; q < 3 * gap; q++) {
        tv[3 * j + q] = tv[3 * src + q];
        cvt_idx a = ta[3 * src + q];
        if (a >= src) {
            a -= delta;
        } else {
            cvt_idx *na = ta + 3 * (size_t)a, from = (cvt_idx)(src + q / 3);
            na[na[0] == from ? 0 : na[1] == from ? 1 : 2] = from - delta;
        }
        ta[3 * j + q] = a;
    }
    dt->n_tri -= gap;
    return CVT_OK;
}

/* Inserts every point in dt->order (already set).  fresh: a build, not a
 * rebuild (see linf_coords). */
static cvt_status insert_all(cvt_dt *dt, int fresh)
{
    size_t n = dt->n_points;
    double t0 = cvt_now();
    for (size_t k = 0; k < n; k++) {
        const double *q = dt->xy + 2 * (size_t)dt->order[k];
        dt->ipts[2 * k] = q[0];
        dt->ipts[2 * k + 1] = q[1];
        dt->dup_of[k] = (cvt_idx)k;
    }
    /* the infinite vertex: NaN makes every predicate filter on a ghost
     * undecided (see conflict) */
    dt->ipts[2 * n] = dt->ipts[2 * n + 1] = NAN;
    dt->cur = dt->ipts;
    dt->ids = dt->order;
    dt->n_tri = dt->n_ghost = 0;
    dt->n_free = 0;
    dt->keep_hints = 0;
    size_t used[3];
    CVT_TRY(seed(dt, n, used));
    CVT_TRY(reserve_tri(dt, 2 * n - 1, 1)); /* 2n - 2 and the spare */
    CVT_TRY(reserve_stack(dt, 2 * 1024)); /* what a repair needs, too */
    CVT_TRY(reserve_bnd(dt, 256));
    cvt_idx hint = 0;
    uint32_t rnd = 0x2545f491u;
    /* The last round of the order (most of the points) makes its
     * triangles in fresh slots, one after the other, rather than in the
     * slots of the earlier rounds' triangles it replaces, which lie
     * anywhere: the triangles of the result then lie in the order of the
     * curve, neighbours close in memory (a rebuild, which reads them all in
     * slot order, is about 15% faster).  This needs room for 2n - 2 slots
     * after the earlier rounds' ones (cvt_dt_build reserves it). */
    dt->reuse_from = 0;
    cvt_status st = CVT_OK;
    for (size_t j = 0; j < n && st == CVT_OK; j++) {
        if (j == used[0] || j == used[1] || j == used[2]) continue;
        if (j == dt->last_round && j > 0 && 2 * j + 8 <= n) {
            size_t s0 = dt->n_tri + dt->n_ghost;
            if (s0 + 2 * n <= dt->cap_tri) dt->reuse_from = s0;
        }
        st = insert_point(dt, (cvt_idx)j, &hint, &rnd);
    }
    if (st == CVT_OK && dt->reuse_from) st = close_gap(dt);
    dt->reuse_from = 0;
    CVT_TRY(st);
    compact(dt, 0);
    /* on the insertion copy, whose Hilbert order keeps a triangle's points
     * close in memory (the caller's order need not) */
    if (dt->norm == CVT_NORM_LINF) CVT_TRY(linf_flips(dt, fresh));
    to_caller_ids(dt);
    /* from now on ipts holds the positions this triangulation is valid for:
     * a rebuild takes vertices out at those positions */
    memcpy(dt->ipts, dt->xy, 2 * n * sizeof *dt->ipts);
    dt->stats.n_tri = dt->n_tri;
    dt->stats.n_hull = dt->n_ghost;
    dt->stats.t_insert = cvt_now() - t0;
    dt->built = 1;
    return CVT_OK;
}

static void reset_stats(cvt_dt *dt, size_t n)
{
    memset(&dt->stats, 0, sizeof dt->stats);
    dt->stats.n_points = n;
}

static cvt_status linf_reinsert(cvt_dt *dt);

cvt_status cvt_dt_build(cvt_dt *dt, const double *xy, size_t n)
{
    double box[4];
    dt->built = 0;
    CVT_TRY(validate(xy, n, box));
    CVT_TRY(reserve_pts(dt, n));
    dt->xy = xy;
    dt->n_points = n;
    dt->cur = xy;
    dt->ids = NULL;
    reset_stats(dt, n);
    /* 2n - 2 and the spare, and room for the slots of the rounds before
     * the last (2 a point, and about 1/8 of the points; see insert_all) */
    size_t extra = n / 4 + n / 32 + 64;
    CVT_TRY(reserve_tri(dt, 2 * n - 1 + extra, 1));
    double t0 = cvt_now();
    hilbert_sort(dt, n, box[0], box[1], box[2], box[3]);
    dt->stats.t_sort = cvt_now() - t0;
    CVT_TRY(insert_all(dt, 1));
    return dt->stats.linf_unsettled == 2 ? linf_reinsert(dt) : CVT_OK;
}

/* ------------------------------------------------------------------ */
/* rebuild by flips */

/* Flips the edge of t opposite its local vertex i with the triangle across. */
static void flip(cvt_dt *dt, cvt_idx t, int i)
{
    cvt_idx *tv = dt->tri_v + 3 * (size_t)t, *ta = dt->tri_adj + 3 * (size_t)t;
    cvt_idx n = ta[i];
    int j = back_index(dt, n, t);
    cvt_idx *nv = dt->tri_v + 3 * (size_t)n, *na = dt->tri_adj + 3 * (size_t)n;
    cvt_idx a = tv[i], b = tv[NXT(i)], c = tv[PRV(i)], d = nv[j];
    cvt_idx tb = ta[NXT(i)], tc = ta[PRV(i)];   /* across c-a, across a-b */
    cvt_idx nc = na[NXT(j)], nb = na[PRV(j)];   /* across b-d, across d-c */
    /* t' = (a, b, d), n' = (a, d, c) */
    tv[0] = a, tv[1] = b, tv[2] = d;
    ta[0] = nc, ta[1] = n, ta[2] = tc;
    nv[0] = a, nv[1] = d, nv[2] = c;
    na[0] = nb, na[1] = tb, na[2] = t;
    cvt_idx *q = dt->tri_adj + 3 * (size_t)nc;
    q[back_index(dt, nc, n)] = t;
    q = dt->tri_adj + 3 * (size_t)tb;
    q[back_index(dt, tb, t)] = n;
    dt->vert_tri[a] = t, dt->vert_tri[b] = t, dt->vert_tri[d] = t;
    dt->vert_tri[c] = n;
}

/* Is the edge of triangle t opposite its local vertex i locally
 * non-Delaunay?  During a repair every ghost has the infinite vertex at local
 * 2.  Between two finite triangles: the exact in-circle test.  Between a
 * finite triangle and a ghost: never (the hull edge stays).  Between two
 * ghosts (a, b, inf) and (b, c, inf), sharing (b, inf): when the hull
 * c -> b -> a turns right at b, which a flip to the edge (a, c) repairs. */
static int edge_bad(cvt_dt *dt, cvt_idx t, int i)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    cvt_idx n = dt->tri_adj[3 * (size_t)t + i];
    const cvt_idx *w = dt->tri_v + 3 * (size_t)n;
    if (v[2] == inf) {
        if (i == 2 || w[2] != inf) return 0;
        if (i == 1) { /* the same edge seen from the neighbour, at its local 0 */
            t = n;
            v = w;
            n = dt->tri_adj[3 * (size_t)t];
            w = dt->tri_v + 3 * (size_t)n;
        }
        /* t = (a, b, inf), n = (b, c, inf) */
        return cvt_orient2d(P(dt, w[1]), P(dt, v[1]), P(dt, v[0]), &dt->stats.pred) < 0;
    }
    if (w[2] == inf) return 0;
    /* L-inf: only the hull here; linf_flips settles the interior after */
    if (dt->norm == CVT_NORM_LINF) return 0;
    cvt_idx d = w[back_index(dt, n, t)];
    return cvt_incircle_sos(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), P(dt, d), v[0],
                            v[1], v[2], d, &dt->stats.pred) > 0;
}

/* Is the hull convex and winding once?  Walks the cycle of ghosts from g0,
 * wherever they are stored.  With every finite triangle counter-clockwise
 * that makes the triangulation an embedding (a branched covering of degree
 * one has no branch points). */
static int hull_ok(cvt_dt *dt, cvt_idx g0)
{
    size_t maxima = 0, steps = 0, limit = dt->n_tri + dt->n_ghost;
    cvt_idx g = g0;
    do {
        /* ghost (a, b, inf); the ghost across (b, inf) is (b, c, inf); the
         * hull runs c -> b -> a counter-clockwise */
        cvt_idx a = dt->tri_v[3 * (size_t)g], b = dt->tri_v[3 * (size_t)g + 1];
        cvt_idx g2 = dt->tri_adj[3 * (size_t)g];
        cvt_idx c = dt->tri_v[3 * (size_t)g2 + 1];
        const double *pa = P(dt, a), *pb = P(dt, b), *pc = P(dt, c);
        int o = cvt_orient2d(pc, pb, pa, &dt->stats.pred);
        if (o < 0) return 0;
        if (o == 0 && !strictly_between(pc, pa, pb)) return 0;
        /* lexicographic local maxima along the hull cycle: one per turn */
        int gt_a = pb[0] > pa[0] || (pb[0] == pa[0] && pb[1] > pa[1]);
        int gt_c = pb[0] > pc[0] || (pb[0] == pc[0] && pb[1] > pc[1]);
        if (gt_a && gt_c) maxima++;
        g = g2;
        if (++steps > limit) return 0;
    } while (g != g0);
    return maxima == 1;
}

/* A ghost triangle, looked for from slot `from` on (where they are stored
 * after a build), then from 0; CVT_NONE if there is none. */
static cvt_idx find_ghost(const cvt_dt *dt, size_t from)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    size_t total = dt->n_tri + dt->n_ghost;
    for (size_t t = from; t < total; t++)
        if (dt->tri_v[3 * t + 2] == inf) return (cvt_idx)t;
    for (size_t t = 0; t < from && t < total; t++)
        if (dt->tri_v[3 * t + 2] == inf) return (cvt_idx)t;
    return CVT_NONE;
}

/* Lawson flips until every edge is locally Delaunay (in the perturbed
 * sense), hull edges included.  Sets *ghost_flips when a hull vertex went
 * inside (then ghosts are no longer all at the end). */
static cvt_status repair(cvt_dt *dt, int *ghost_flips)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    size_t total = dt->n_tri + dt->n_ghost;
    CVT_TRY(reserve_stack(dt, 2 * 1024));
    size_t top = 0;
    cvt_idx *st = dt->stack;
    for (size_t t = 0; t < total; t++) {
        if (dt->tri_v[3 * t] == DEAD) continue;
        for (int i = 0; i < 3; i++) {
            cvt_idx n = dt->tri_adj[3 * t + i];
            if (n < t) continue; /* each edge once */
            if (!edge_bad(dt, (cvt_idx)t, i)) continue;
            /* a bad edge: flip it and settle the consequences at once, so
             * the stack stays short */
            st[top++] = (cvt_idx)(3 * t + (size_t)i);
            while (top) {
                cvt_idx code = st[--top];
                cvt_idx s = code / 3;
                int e = (int)(code % 3);
                if (!edge_bad(dt, s, e)) continue;
                if (dt->tri_v[3 * (size_t)s + 2] == inf) {
                    /* ghost pair: flip from the ghost whose local 0 faces
                     * the shared edge, giving (a, b, c) and (a, c, inf) */
                    if (e == 1) s = dt->tri_adj[3 * (size_t)s + 1], e = 0;
                    *ghost_flips = 1;
                }
                cvt_idx m = dt->tri_adj[3 * (size_t)s + e];
                flip(dt, s, e);
                dt->stats.flips++;
                if (top + 4 > dt->cap_stack) {
                    CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 16));
                    st = dt->stack;
                }
                /* s = (a, b, d), m = (a, d, c): their outer edges */
                st[top++] = 3 * s + 0;
                st[top++] = 3 * s + 2;
                st[top++] = 3 * m + 0;
                st[top++] = 3 * m + 1;
            }
        }
    }
    return CVT_OK;
}

/* L-inf: Bowyer-Watson with the in-square test leaves triangles whose
 * circumsquare holds another point, because the new fan of an insertion is
 * not Delaunay by construction as in L2 (there is no lifting).  Lawson flips
 * with the in-square test then take each edge whose opposite vertex lies in
 * the square, when the quadrilateral is convex.  Without a lifting nothing
 * guarantees termination, and flips do cycle: five points in convex
 * position whose three triangles keep trading diagonals (uniform random sets
 * of 1e5 points have such pentagons).  So each triangle slot may take part in
 * at most FLIP_CAP flips, which bounds the work by FLIP_CAP n / 2 (twice:
 * see linf_global) and stops a cycle after a few rounds; an acyclic sequence
 * never comes near the cap, so it ends where it would without one.  The
 * total stays bounded as well. */
enum { FLIP_CAP = 24 };

/* The flip state shared by the passes below: the finite triangles are
 * slots 0..nt-1 (ghosts after them); nflip counts the flips of each slot
 * (its low bits, LINF_COUNT), and flags the slots the global pass has to
 * search (LINF_MARK, `marks` of them set so far, see linf_mark), those
 * ever marked, which the settling pass looks at (LINF_CAND, see
 * linf_settle), and those a search has seen (LINF_SEEN, see linf_inside). */
enum { LINF_COUNT = 0x1f, LINF_CAND = 0x20, LINF_MARK = 0x40, LINF_SEEN = 0x80 };
typedef struct linf_flip_state {
    size_t nt, budget, marks;
    uint8_t *nflip;
    int fresh; /* a build: linf_coords may allocate */
    /* the distinct x (axis 0) and y (axis 1) coordinates of the points,
     * ascending, once made (NULL before; see linf_coords), and the
     * triangles the searches have visited so far */
    const double *crd[2];
    size_t ncrd[2], looked;
    int crd_tried;
} linf_flip_state;

/* Slot t may hold a point strictly inside its conflict region that no flip
 * of an edge of t removes: an opposite vertex lies inside the region but
 * the flip is not possible, or it lies on the region's boundary, where the
 * tie rule spoke. */
static inline void linf_mark(linf_flip_state *fs, cvt_idx t)
{
    if (!(fs->nflip[t] & LINF_MARK)) fs->marks++;
    fs->nflip[t] |= LINF_MARK | LINF_CAND;
}

/* The in-square filter on the triangle in slot t and the vertex across its
 * edge i (finite on both sides): marks t unless d is certainly outside. */
static inline void linf_check_side(cvt_dt *dt, linf_flip_state *fs, cvt_idx t, int i)
{
    cvt_idx n = dt->tri_adj[3 * (size_t)t + i];
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    cvt_idx d = dt->tri_v[3 * (size_t)n + back_index(dt, n, t)];
    if (cvt_insquare_filter(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), P(dt, d)) >= 0)
        linf_mark(fs, t);
}

/* Flips edge i of t (finite on both sides) when the cap allows it and the
 * quadrilateral is strictly convex, and pushes the edges around it onto the
 * stack at *top; *flipped tells whether it did. */
static cvt_status linf_flip_push(cvt_dt *dt, linf_flip_state *fs, cvt_idx t,
                                 int i, size_t *top, int *flipped)
{
    *flipped = 0;
    size_t nt = fs->nt;
    uint8_t *nflip = fs->nflip;
    cvt_idx n = dt->tri_adj[3 * (size_t)t + i];
    if ((size_t)n >= nt || !fs->budget) return CVT_OK;
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    cvt_idx d = dt->tri_v[3 * (size_t)n + back_index(dt, n, t)];
    const double *pa = P(dt, v[i]), *pb = P(dt, v[NXT(i)]), *pc = P(dt, v[PRV(i)]),
                 *pd = P(dt, d);
    if (cvt_orient2d(pa, pb, pd, &dt->stats.pred) <= 0 ||
        cvt_orient2d(pa, pd, pc, &dt->stats.pred) <= 0)
        return CVT_OK;
    if ((nflip[t] & LINF_COUNT) >= FLIP_CAP || (nflip[n] & LINF_COUNT) >= FLIP_CAP)
        return CVT_OK;
    nflip[t]++;
    nflip[n]++;
    flip(dt, t, i);
    dt->stats.flips++;
    fs->budget--;
    *flipped = 1;
    /* t = (a, b, d), n = (a, d, c): the new diagonal is not tested again by
     * the flips (with both diagonals in conflict they would only trade it
     * back and forth), but its two sides are looked at for the global pass */
    linf_check_side(dt, fs, t, 1);
    linf_check_side(dt, fs, n, 2);
    if (*top + 10 > dt->cap_stack) CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 16));
    cvt_idx *st = dt->stack;
    st[(*top)++] = 3 * t + 0;
    st[(*top)++] = 3 * t + 2;
    st[(*top)++] = 3 * n + 0;
    st[(*top)++] = 3 * n + 1;
    /* the outer triangles' side of the four outer edges, too: the in-square
     * test is not symmetric */
    cvt_idx qs[2] = {t, n};
    for (int a = 0; a < 2; a++)
        for (int e = 0; e < 3; e++) {
            cvt_idx o = dt->tri_adj[3 * (size_t)qs[a] + e];
            if ((size_t)o >= nt || o == t || o == n) continue;
            st[(*top)++] = (cvt_idx)(3 * (size_t)o + (size_t)back_index(dt, o, qs[a]));
        }
    return CVT_OK;
}

/* Lawson flips from the edge sides on the stack (top of them) until it is
 * empty or the budget is spent. */
static cvt_status linf_lawson(cvt_dt *dt, linf_flip_state *fs, size_t top)
{
    while (top && fs->budget) {
        cvt_idx code = dt->stack[--top];
        cvt_idx t = code / 3;
        int i = (int)(code % 3);
        cvt_idx n = dt->tri_adj[3 * (size_t)t + i];
        if ((size_t)n >= fs->nt) continue;
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        cvt_idx d = dt->tri_v[3 * (size_t)n + back_index(dt, n, t)];
        uint64_t ties = dt->stats.pred.insquare_ties;
        if (insquare(dt, v[0], v[1], v[2], d) <= 0) {
            if (dt->stats.pred.insquare_ties != ties) linf_mark(fs, t);
            continue;
        }
        int flipped;
        CVT_TRY(linf_flip_push(dt, fs, t, i, &top, &flipped));
        if (!flipped) linf_mark(fs, t);
    }
    return CVT_OK;
}

static cvt_status linf_global(cvt_dt *dt, linf_flip_state *fs);
static cvt_status linf_settle(cvt_dt *dt, linf_flip_state *fs);

static __attribute__((noinline)) cvt_status linf_flips(cvt_dt *dt, int fresh)
{
    size_t nt = dt->n_tri;
    CVT_TRY(reserve_stack(dt, 2 * 1024));
    /* flips per slot, one byte each, in first_of: free once insertion is
     * over, and its 4 (n + 1) bytes hold the 2n - 2 triangles at most */
    linf_flip_state fs = {nt,     20 * nt + 1000, 0, (uint8_t *)(void *)dt->first_of,
                          fresh,  {NULL, NULL},   {0, 0}, 0, 0};
    CVT_ASSERT(nt <= 4 * ((size_t)dt->n_points + 1));
    memset(fs.nflip, 0, nt);
    /* Every edge side is a seed, taken from the last slot down, and the
     * consequences of a flip are settled before the next seed: the order a
     * stack holding all the seeds under the work would give, without
     * storing the seeds.  The scan tests a slot's three edges against one
     * prepared triangle (its box and conflict region worked out once), and
     * only a seed that fails goes on the stack (where it is tested again,
     * with the rest of the flip conditions).  The tests are counted in a
     * local: an increment in memory each test makes a chain of stores and
     * loads through the whole scan (and fs's budget, of the same type, is
     * read again after each). */
    uint64_t tests = 0;
    /* the triangle arrays stay where they are: flips only rewrite them */
    const cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    for (size_t t0 = nt; t0-- > 0 && fs.budget;) {
        const cvt_idx *v0 = tv + 3 * t0;
        cvt_insquare_tri q0;
        cvt_insquare_prepare(P(dt, v0[0]), P(dt, v0[1]), P(dt, v0[2]), &q0);
        /* the vertex of n0 off the edge shared with t0, without reading
         * n0's neighbours: a difference of index sums, modulo 2^32 */
        cvt_idx vs = v0[0] + v0[1] + v0[2];
        for (int i0 = 3; i0-- > 0 && fs.budget;) {
            cvt_idx n0 = ta[3 * t0 + (size_t)i0];
            if ((size_t)n0 >= nt) continue;
            const cvt_idx *w0 = tv + 3 * (size_t)n0;
            cvt_idx d0 = (cvt_idx)(w0[0] + w0[1] + w0[2] - vs + v0[i0]);
            tests++;
            if (cvt_insquare_filter_tri(&q0, P(dt, d0)) < 0) continue;
            size_t flips0 = dt->stats.flips;
            dt->stack[0] = (cvt_idx)(3 * t0 + (size_t)i0);
            CVT_TRY(linf_lawson(dt, &fs, 1));
            if (dt->stats.flips != flips0) { /* t0 changed */
                cvt_insquare_prepare(P(dt, v0[0]), P(dt, v0[1]), P(dt, v0[2]), &q0);
                vs = v0[0] + v0[1] + v0[2];
            }
        }
    }
    dt->stats.pred.insquare += tests;
    if (fs.marks) CVT_TRY(linf_global(dt, &fs)); /* see there */
    return CVT_OK;
}

/* The distinct coordinates of the points along each axis, sorted, for
 * the searches of linf_inside and linf_holds_pts.  A search there costs the triangles that meet the
 * region's box, and on points on a few lines that is most of the pass: on
 * 2e5 points on ten vertical lines nearly every candidate is a flat sliver
 * across the strip between two neighbouring lines, whose box spans a run of
 * hundreds of points on each line, and every one of them was good, with
 * nothing strictly inside the box at all (the 43172 searches spent the
 * whole work bound, 1.2e8, and left 2.4e5 candidates unlooked at), and
 * the global pass's bounded searches (linf_inside) took a seventh of the
 * build once that was gone.  So once the searches have visited 4
 * triangles a finite one (a few triangle visits a point cost about what
 * the sort does; uniform points never come near), the coordinates are sorted, into dt->bnd, the cavity boundary's
 * scratch, which is free after insertion.  Only a build may grow it there:
 * a rebuild (in the Lloyd loop, which does not allocate) uses the room a
 * build of the same structure left, or does without.  Either way the
 * answers are the same; only the work charged differs. */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static cvt_status linf_coords(cvt_dt *dt, linf_flip_state *fs)
{
    size_t n = dt->n_points;
    fs->crd_tried = 1;
    if (n > (SIZE_MAX / sizeof(cvt_idx) - 64) / 4) return CVT_OK;
    size_t need = 4 * n + 64; /* two arrays of n doubles, in cvt_idx words */
    if (need > dt->cap_bnd) {
        if (!fs->fresh) return CVT_OK;
        CVT_TRY(cvt_grow(dt->alloc, (void **)&dt->bnd, &dt->cap_bnd, need, sizeof(cvt_idx)));
    }
    double *c = (double *)(void *)dt->bnd;
    for (int ax = 0; ax < 2; ax++) {
        double *v = c + (size_t)ax * n;
        for (size_t i = 0; i < n; i++) v[i] = P(dt, (cvt_idx)i)[ax];
        qsort(v, n, sizeof *v, cmp_double);
        size_t m = 0;
        for (size_t i = 0; i < n; i++)
            if (m == 0 || v[i] != v[m - 1]) v[m++] = v[i];
        fs->crd[ax] = v;
        fs->ncrd[ax] = m;
    }
    return CVT_OK;
}

/* Does some coordinate v[0..n) (ascending) lie strictly between lo and
 * hi? */
static int coord_between(const double *v, size_t n, double lo, double hi)
{
    size_t a = 0, b = n; /* the first v[i] > lo is in [a, b] */
    while (a < b) {
        size_t m = a + (b - a) / 2;
        if (v[m] > lo) b = m;
        else a = m + 1;
    }
    return a < n && v[a] < hi;
}

/* The box of the conflict region of (a, b, c) as the searches take it
 * (see linf_holds_pts): box = {x0, x1, y0, y1}, the sides that lie on the
 * side lines of the bounding box exact, a rounded one moved out by a
 * margin that covers its rounding, so that every point strictly inside the
 * region lies strictly inside the box.  Returns 0 when the triple has no
 * circumsquare (box untouched). */
static int linf_search_box(const double *pa, const double *pb, const double *pc, double box[4])
{
    double r[4];
    int rounded;
    if (cvt_insquare_region(pa, pb, pc, r, &rounded) == 0) return 0;
    double tol = 0x1p-40 * (fabs(r[0]) + fabs(r[1]) + fabs(r[2]) + fabs(r[3]));
    box[0] = r[0] - (rounded & 1 ? tol : 0.0), box[1] = r[1] + (rounded & 2 ? tol : 0.0);
    box[2] = r[2] - (rounded & 4 ? tol : 0.0), box[3] = r[3] + (rounded & 8 ? tol : 0.0);
    return 1;
}

/* With the coordinates made: 1 when no point lies strictly inside box =
 * {x0, x1, y0, y1}, because none has its x strictly between x0 and x1 or
 * none its y strictly between y0 and y1. */
static int linf_box_empty(const linf_flip_state *fs, const double box[4])
{
    return fs->crd[0] && (!coord_between(fs->crd[0], fs->ncrd[0], box[0], box[1]) ||
                          !coord_between(fs->crd[1], fs->ncrd[1], box[2], box[3]));
}

/* With the coordinates made: 1 when no point lies strictly inside the
 * conflict region of (a, b, c), or the triple has no circumsquare.  The
 * region lies in linf_search_box's box (and a point strictly inside it
 * strictly inside the box), so an empty box proves it: on the strip
 * between two neighbouring lines x = x1 and x = x2 (no point with x1 < x <
 * x2), a sliding triple's region is its bounding box [x1, x2] x [ymin,
 * ymax], exact, and nothing is strictly inside; a unique square grown across
 * the strip reaches over a line, and is searched as before. */
static int linf_region_empty(const linf_flip_state *fs, const double *pa, const double *pb,
                             const double *pc)
{
    if (!fs->crd[0]) return 0;
    double box[4];
    if (!linf_search_box(pa, pb, pc, box)) return 1;
    return linf_box_empty(fs, box);
}

/* Makes the coordinates when the searches have done enough work for it
 * (see linf_coords). */
static inline cvt_status linf_coords_due(cvt_dt *dt, linf_flip_state *fs)
{
    if (fs->crd_tried || fs->looked < 4 * fs->nt) return CVT_OK;
    return linf_coords(dt, fs);
}

/* A vertex strictly inside the conflict region of the finite triangle t
 * (cvt_insquare_strict), looked for among the triangles near t whose edges
 * reach into the region's box, or CVT_NONE.  Triples without a
 * circumsquare are not looked at.  Bounded: LINF_NEAR triangles at most.
 * The triangles seen carry bit 7 of their flip count meanwhile. */
enum { LINF_NEAR = 64 };

static inline double min_d(double a, double b) { return a < b ? a : b; }
static inline double max_d(double a, double b) { return a > b ? a : b; }

static cvt_status linf_inside(cvt_dt *dt, linf_flip_state *fs, cvt_idx t, cvt_idx *pfound)
{
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    const double *pa = P(dt, v[0]), *pb = P(dt, v[1]), *pc = P(dt, v[2]);
    double cx, cy, h, lx, ly;
    *pfound = CVT_NONE;
    int kind = cvt_linf_circumsquare(pa, pb, pc, &cx, &cy, &h);
    if (kind == 0) return CVT_OK;
    if (kind == 1) {
        lx = ly = h;
    } else { /* sliding: the common rectangle, the bounding box */
        double box[4];
        cvt_insquare_box(pa, pb, pc, box);
        cx = 0.5 * box[0] + 0.5 * box[1], lx = 0.5 * box[1] - 0.5 * box[0];
        cy = 0.5 * box[2] + 0.5 * box[3], ly = 0.5 * box[3] - 0.5 * box[2];
    }
    /* the region's box, rounded, and a margin that certainly covers the
     * rounding: a vertex further out is outside, the strict test decides
     * the others; a triangle is entered across an edge that reaches into
     * the rounded box */
    double x0 = cx - lx, x1 = cx + lx, y0 = cy - ly, y1 = cy + ly;
    double tol = 0x1p-40 * (fabs(cx) + fabs(cy) + h);
    /* what the search returns is strictly inside the region: none when
     * no point can be (see linf_region_empty) */
    CVT_TRY(linf_coords_due(dt, fs));
    if (linf_region_empty(fs, pa, pb, pc)) return CVT_OK;
    cvt_idx seen[LINF_NEAR], found = CVT_NONE;
    uint8_t *nflip = fs->nflip;
    size_t ns = 0, nt = fs->nt;
    seen[ns++] = t;
    nflip[t] |= LINF_SEEN;
    for (size_t k = 0; k < ns && found == CVT_NONE; k++) {
        const cvt_idx *w = dt->tri_v + 3 * (size_t)seen[k];
        for (int i = 0; i < 3; i++) {
            cvt_idx u = w[i];
            const double *pu = P(dt, u);
            if (pu[0] <= x0 - tol || pu[0] >= x1 + tol || pu[1] <= y0 - tol ||
                pu[1] >= y1 + tol || u == v[0] || u == v[1] || u == v[2])
                continue;
            if (cvt_insquare_strict(pa, pb, pc, pu) > 0) {
                found = u;
                break;
            }
        }
        for (int i = 0; i < 3 && found == CVT_NONE; i++) {
            cvt_idx nb = dt->tri_adj[3 * (size_t)seen[k] + i];
            if ((size_t)nb >= nt || (nflip[nb] & LINF_SEEN)) continue;
            const double *e0 = P(dt, w[NXT(i)]), *e1 = P(dt, w[PRV(i)]);
            if (max_d(e0[0], e1[0]) <= x0 || min_d(e0[0], e1[0]) >= x1 ||
                max_d(e0[1], e1[1]) <= y0 || min_d(e0[1], e1[1]) >= y1)
                continue;
            if (ns == LINF_NEAR) {
                k = ns; /* give up */
                break;
            }
            nflip[nb] |= LINF_SEEN;
            seen[ns++] = nb;
        }
    }
    for (size_t k = 0; k < ns; k++) nflip[seen[k]] &= (uint8_t)~LINF_SEEN;
    fs->looked += ns;
    *pfound = found;
    return CVT_OK;
}

/* Brings vertex q, strictly inside the conflict region of t, next to t's
 * corner: each step flips the edge of the current triangle that q lies
 * beyond (edge 0 of both triangles a flip leaves, opposite the corner kept),
 * which walks the triangle towards q as in the insertion of an edge.  The
 * edges around each flip go on the stack for the Lawson pass after it.
 * At most LINF_STEPS flips. */
enum { LINF_STEPS = 16 };

static cvt_status linf_reach(cvt_dt *dt, linf_flip_state *fs, cvt_idx t,
                             cvt_idx q, size_t *top)
{
    const double *pq = P(dt, q);
    for (int step = 0; step < LINF_STEPS; step++) {
        /* q lies beyond one or two edges of t: the first that flips */
        int flipped = 0;
        cvt_idx n = CVT_NONE;
        for (int e = 0; e < 3 && !flipped; e++) {
            const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
            if (cvt_orient2d(P(dt, v[NXT(e)]), P(dt, v[PRV(e)]), pq, &dt->stats.pred) >= 0)
                continue;
            n = dt->tri_adj[3 * (size_t)t + e];
            CVT_TRY(linf_flip_push(dt, fs, t, e, top, &flipped));
        }
        if (!flipped) return CVT_OK;
        /* t = (a, b, d), n = (a, d, c): go on from the one whose edge
         * opposite a still has q beyond it */
        if (dt->tri_v[3 * (size_t)t + 2] == q) return CVT_OK;
        const cvt_idx *w = dt->tri_v + 3 * (size_t)t;
        if (cvt_orient2d(P(dt, w[1]), P(dt, w[2]), pq, &dt->stats.pred) < 0) continue;
        w = dt->tri_v + 3 * (size_t)n;
        if (cvt_orient2d(P(dt, w[1]), P(dt, w[2]), pq, &dt->stats.pred) >= 0) return CVT_OK;
        t = n;
    }
    return CVT_OK;
}

/* The global pass.  Local flips end where no edge can be flipped, which in
 * L2 (a lifting) means every circle is empty, but not here.  With ties, four
 * points can lie on the boundary of one square that holds a fifth point
 * inside, so that neither diagonal of their quadrilateral is empty, while
 * the empty triangulation joins the fifth point to them: it is two flips
 * away, through a state the in-square test does not prefer (the shifted
 * grid of tests/test_cells_linf.c: triangle (5, 3) (5, 4) (4.5, 2) around
 * (4, 3)).  Without ties, an opposite vertex inside the square across a
 * quadrilateral that is not convex, or a flip cycle stopped by the cap,
 * leave the same kind of triangle (uniform sets of a few thousand points
 * have some).  Such a triangle nearly always has an opposite vertex in its
 * closed conflict region (in L2 that is the classical lemma, that a point
 * inside a circle is seen through an edge whose opposite vertex is inside
 * too; in L-inf it is not a theorem, and a few of the triangles left over on
 * sets of thousands of points on a few vertical lines lack one), and that
 * is what linf_mark records.  Each marked triangle is searched for a vertex
 * strictly inside; one found is brought next to it by linf_reach, and the
 * edges around are settled by Lawson flips, which mark again.  Bounded by
 * the flip caps (counted afresh), the budget and LINF_ROUNDS rounds; for
 * uniform points it costs well under one per cent of the build.  It is a
 * repair, not a proof: on such vertical-line sets of thousands of points
 * some triangles stay, where flips cycle through quadrilaterals with three
 * points on one line; the settling pass after it (linf_settle) takes
 * those. */
enum { LINF_ROUNDS = 8 };

static cvt_status linf_global(cvt_dt *dt, linf_flip_state *fs)
{
    size_t nt = fs->nt;
    /* the moves below are not the ones a flip cycle repeats: a fresh cap */
    for (size_t t = 0; t < nt; t++) fs->nflip[t] &= (uint8_t)~LINF_COUNT;
    for (int round = 0; round < LINF_ROUNDS && fs->marks && fs->budget; round++) {
        fs->marks = 0;
        for (size_t t = 0; t < nt && fs->budget; t++) {
            if (!(fs->nflip[t] & LINF_MARK)) continue;
            fs->nflip[t] &= (uint8_t)~LINF_MARK;
            const cvt_idx *v = dt->tri_v + 3 * t;
            const double *p0 = P(dt, v[0]), *p1 = P(dt, v[1]), *p2 = P(dt, v[2]);
            double box[4];
            cvt_insquare_box(p0, p1, p2, box);
            int tie = 0;
            for (int i = 0; i < 3 && !tie; i++) {
                cvt_idx n = dt->tri_adj[3 * t + (size_t)i];
                if ((size_t)n >= nt) continue;
                cvt_idx d = dt->tri_v[3 * (size_t)n + back_index(dt, n, (cvt_idx)t)];
                tie = cvt_insquare_filter_box(p0, p1, p2, box, P(dt, d)) >= 0;
            }
            if (!tie) continue;
            cvt_idx q;
            CVT_TRY(linf_inside(dt, fs, (cvt_idx)t, &q));
            if (q == CVT_NONE) continue;
            size_t top = 0;
            CVT_TRY(linf_reach(dt, fs, (cvt_idx)t, q, &top));
            CVT_TRY(linf_lawson(dt, fs, top));
        }
    }
    return linf_settle(dt, fs);
}

/* The settling pass, after the global one.  The passes above are guided
 * by the in-square test, which is not a lifting, and on sets with many
 * shared coordinates they stall with triangles whose region holds a vertex
 * strictly inside.  The typical case: two lines y = y0 and y = y1 with
 * many points each, and the strip between them triangulated "sheared":
 * every edge across the strip runs from a point of one line to a point of
 * the other far to the side, so that every triangle is a sliver whose
 * square (side the sliver's width, more than the strip's height) reaches
 * over the next points of the lines; or one point of y0 joined to a long
 * run of points of y1 by a fan.  No flip inside a fan is possible (three of
 * the four points are on one line), and a flip elsewhere trades one such
 * sliver for another that the in-square test likes no better, so Lawson
 * flips do not move, and the global pass (one vertex brought next to one
 * triangle) does not either: the strip has to be un-sheared step by step,
 * from the ends of the sheared part.
 * This pass is guided by the property itself.  A triangle is bad when it
 * has a circumsquare (unique or sliding) and some vertex lies strictly
 * inside its conflict region (exact, and found by an exhaustive search:
 * linf_holds); whether it is bad depends on its three vertices only, never
 * on the rest of the triangulation.  Triangles touching the hull count too
 * (on 3 of 160 sets of lines at shared coordinates, seeds 21 to 100, such
 * triangles held a point while the pass left them out), though one may be
 * bad whatever the triangulation: the L-inf Delaunay graph need not cover
 * the convex hull, and a triangle filling a pocket it leaves there has no
 * empty square.  Such a triangle only costs the moves tried on it.  The potential is the sum over the bad triangles of the
 * side of their smallest square.  A move is a sequence of up to LINF_DEPTH
 * flips starting at an edge of a bad triangle, each at an outer edge of
 * the two triangles the one before made; it is kept when it lowers the
 * potential (by more than rounding could account for: the sums compared
 * are of at most 2 LINF_DEPTH terms) and undone otherwise.  Every kept move
 * lowers the potential, so the pass cannot cycle and ends, whatever the
 * order of work (within the flip budget as well).  In a sheared strip the
 * flip at the end of the sheared part lowers the widths of the two
 * triangles it replaces, so the shear is undone one flip at a time.
 * Where no such move helps (a fan whose far end needs an apex across the
 * lines, many flips away), a bad triangle is replaced by force: see
 * linf_force.  Candidates: the slots linf_mark ever flagged (LINF_CAND), on
 * a list, and the slots of the triangles a kept move makes.  On uniform
 * points nearly every candidate is good at once: one search each.  Bounds:
 * the flip budget counts the flips kept; LINF_EFFORT flips a triangle
 * plus LINF_EFFORT_MIN (tried, undone ones included) for the whole pass.
 * Not a proof either: a set that needs more than the bounds keeps bad
 * triangles.  Where every local test is a tie (a fan's apex pinned by a
 * third point whose square takes in the next point of the apex's line,
 * with all three vertices across on the square's edge), the pass clears
 * the set only by trying and undoing moves many times: the hardest known
 * set (three vertical and three horizontal lines at the same coordinates,
 * 4200 points, in tests/test_dt_linf_stress.c) needs about 1.8e6 flips
 * tried and 2e8 units of work; the work is bounded (LINF_VISITS below). */
/* The pass's work (triangles visited by its searches and walks, pairs
 * compared) is bounded by LINF_VISITS a finite triangle plus
 * LINF_VISITS_MIN: without a bound, 2e5 points on ten vertical lines took
 * minutes (searches over long slivers' squares, forced edges walked across
 * strips) where the build alone takes about 2 s; with it, about 8 s, all
 * of the bound spent (since the searches skip boxes that no coordinate
 * reaches into, linf_coords, the pass ends there with its list empty after
 * 2.4e5 units, and none of the 160 sets of lines at shared coordinates
 * of the stress test's kind, seeds 21 to 100, runs out of it).  The
 * constant parts are what the hardest of the stress sets needs, so small
 * sets are settled fully: lines at shared coordinates, seed 63 turned
 * (4200 points), tries about 1.8e6 flips in 2e8 units of work; with 1e5
 * flips and 1e8 units it stopped early and kept 55 bad triangles.  When the work runs
 * out, the move under way is undone and the pass stops. */
#ifndef LINF_VISITS
#define LINF_VISITS 64
#endif
#ifndef LINF_VISITS_MIN
#define LINF_VISITS_MIN 100000000
#endif
/* and, below LINF_SMALL finite triangles, LINF_VISITS_SMALL for each one
 * short of it: small sets get about three times LINF_VISITS_MIN, sets of
 * 1e5 points and more no more than before (2e5 points on ten vertical
 * lines, which spent it all before linf_coords, took 11 s with 3e8 for all
 * instead of 6.4 s) */
enum { LINF_SMALL = 200000, LINF_VISITS_SMALL = 1000 };
enum { LINF_DEPTH = 3, LINF_EFFORT = 64, LINF_EFFORT_MIN = 2000000 };
/* the triangles the pass could not fix that it looks at again at the end;
 * past that many it reports itself unsettled */
enum { LINF_DOUBT = 256 };

typedef struct linf_settle_state {
    linf_flip_state *fs;
    uint8_t *hull; /* hull[v]: v is on the hull */
    size_t work;   /* the candidates: dt->stack[0..work) */
    size_t effort; /* flips left to try, undone ones included */
    size_t visits; /* triangles the searches may still visit */
    int spent;     /* visits ran out: the pass stops (see linf_settle) */
} linf_settle_state;

/* Charges k units of work (a triangle visited, a step walked, a pair
 * compared); 0 when they are not left (ss->spent set). */
static inline int linf_charge(linf_settle_state *ss, size_t k)
{
    if (ss->visits >= k) {
        ss->visits -= k;
        return 1;
    }
    ss->spent = 1;
    return 0;
}
static inline int linf_visit(linf_settle_state *ss) { return linf_charge(ss, 1); }

/* Does a vertex lie strictly inside the conflict region of the triangle
 * (a, b, c) (cvt_insquare_strict)?  *holds = -1: it has no circumsquare.
 * The search starts from the finite triangle t, which must meet the region
 * (one of a, b and c is a vertex of t).
 * The search visits every finite triangle that meets the region's box: the
 * box meets the hull in a convex set, so those triangles are connected
 * across edges that meet the box.  The box's sides on the side lines of
 * the triangle's bounding box are exact and taken as they are (a vertex or
 * an edge that only touches one is outside the open region: on a grid,
 * that halves the search), the side a (U) square hangs out to is rounded
 * and taken with a margin that covers the rounding (cvt_insquare_region);
 * the exact test decides each vertex.  The queue is dt->stack above the candidates; the slots visited
 * carry LINF_SEEN meanwhile. */
static cvt_status linf_holds_pts(cvt_dt *dt, linf_settle_state *ss, cvt_idx a, cvt_idx b,
                                 cvt_idx c, cvt_idx t, int *holds)
{
    const double *pa = P(dt, a), *pb = P(dt, b), *pc = P(dt, c);
    double box[4];
    *holds = -1;
    if (!linf_search_box(pa, pb, pc, box)) return CVT_OK;
    *holds = 0;
    double x0 = box[0], x1 = box[1], y0 = box[2], y1 = box[3];
    /* The search below tests only the vertices u with x0 < ux < x1 and
     * y0 < uy < y1.  When no point has its x (or its y) strictly between
     * those bounds, it tests none and finds nothing: the answer, 0, is
     * known without it (every vertex is a point, cur[0..n_points) read
     * through P, which linf_coords sorted). */
    linf_flip_state *fs = ss->fs;
    CVT_TRY(linf_coords_due(dt, fs));
    if (fs->crd[0]) {
        if (!linf_visit(ss)) return CVT_OK;
        if (linf_box_empty(fs, box)) return CVT_OK;
    }
    uint8_t *nflip = ss->fs->nflip;
    size_t nt = ss->fs->nt, base = ss->work, end = base;
    if (end + 1 > dt->cap_stack) CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
    dt->stack[end++] = t;
    nflip[t] |= LINF_SEEN;
    for (size_t k = base; k < end && !*holds && linf_visit(ss); k++) {
        cvt_idx s = dt->stack[k];
        const cvt_idx *w = dt->tri_v + 3 * (size_t)s;
        for (int i = 0; i < 3; i++) {
            cvt_idx u = w[i];
            const double *pu = P(dt, u);
            if (u == a || u == b || u == c || pu[0] <= x0 || pu[0] >= x1 || pu[1] <= y0 ||
                pu[1] >= y1)
                continue;
            if (cvt_insquare_strict(pa, pb, pc, pu) > 0) {
                *holds = 1;
                break;
            }
        }
        for (int i = 0; i < 3 && !*holds; i++) {
            cvt_idx nb = dt->tri_adj[3 * (size_t)s + i];
            if ((size_t)nb >= nt || (nflip[nb] & LINF_SEEN)) continue;
            const double *e0 = P(dt, w[NXT(i)]), *e1 = P(dt, w[PRV(i)]);
            if (max_d(e0[0], e1[0]) <= x0 || min_d(e0[0], e1[0]) >= x1 ||
                max_d(e0[1], e1[1]) <= y0 || min_d(e0[1], e1[1]) >= y1)
                continue;
            if (end + 1 > dt->cap_stack) CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
            nflip[nb] |= LINF_SEEN;
            dt->stack[end++] = nb;
        }
    }
    for (size_t k = base; k < end; k++) nflip[dt->stack[k]] &= (uint8_t)~LINF_SEEN;
    fs->looked += end - base;
    return CVT_OK;
}

static cvt_status linf_holds(cvt_dt *dt, linf_settle_state *ss, cvt_idx t, int *holds)
{
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    return linf_holds_pts(dt, ss, v[0], v[1], v[2], t, holds);
}

/* The cost of the finite triangle t in the potential: 0 unless it is bad,
 * else the side of its smallest square (rounded; only compared). */
static cvt_status linf_cost(cvt_dt *dt, linf_settle_state *ss, cvt_idx t, double *cost)
{
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    *cost = 0.0;
    int holds;
    CVT_TRY(linf_holds(dt, ss, t, &holds));
    if (holds > 0) {
        double box[4];
        cvt_insquare_box(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), box);
        *cost = max_d(box[1] - box[0], box[3] - box[2]);
    }
    return CVT_OK;
}

/* Puts slot t on the list of candidates, once. */
static cvt_status linf_candidate(cvt_dt *dt, linf_settle_state *ss, cvt_idx t)
{
    uint8_t *nflip = ss->fs->nflip;
    if (nflip[t] & LINF_CAND) return CVT_OK;
    if (ss->work + 1 > dt->cap_stack) CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
    nflip[t] |= LINF_CAND;
    dt->stack[ss->work++] = t;
    return CVT_OK;
}

/* Can edge i of the finite triangle t be flipped: a finite triangle across
 * and a strictly convex quadrilateral? */
static int linf_can_flip(cvt_dt *dt, size_t nt, cvt_idx t, int i)
{
    cvt_idx n = dt->tri_adj[3 * (size_t)t + i];
    if ((size_t)n >= nt) return 0;
    const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
    cvt_idx d = dt->tri_v[3 * (size_t)n + back_index(dt, n, t)];
    const double *pa = P(dt, v[i]), *pb = P(dt, v[NXT(i)]), *pc = P(dt, v[PRV(i)]),
                 *pd = P(dt, d);
    return cvt_orient2d(pa, pb, pd, &dt->stats.pred) > 0 &&
           cvt_orient2d(pa, pd, pc, &dt->stats.pred) > 0;
}

/* Two slots as they were before a flip, for linf_restore. */
typedef struct linf_saved {
    cvt_idx s[2], v[6], a[6];
} linf_saved;

static void linf_save(const cvt_dt *dt, cvt_idx t, cvt_idx n, linf_saved *sv)
{
    sv->s[0] = t, sv->s[1] = n;
    for (int k = 0; k < 2; k++)
        for (int e = 0; e < 3; e++) {
            sv->v[3 * k + e] = dt->tri_v[3 * (size_t)sv->s[k] + e];
            sv->a[3 * k + e] = dt->tri_adj[3 * (size_t)sv->s[k] + e];
        }
}

/* Undoes a flip of the two slots saved exactly (a flip back would swap
 * the slots' triangles): the same triangles in the same slots in the same
 * local order, and the outer neighbours pointing back at them. */
static void linf_restore(cvt_dt *dt, const linf_saved *sv)
{
    for (int k = 0; k < 2; k++)
        for (int e = 0; e < 3; e++) {
            dt->tri_v[3 * (size_t)sv->s[k] + e] = sv->v[3 * k + e];
            dt->tri_adj[3 * (size_t)sv->s[k] + e] = sv->a[3 * k + e];
        }
    for (int k = 0; k < 2; k++) {
        cvt_idx t = sv->s[k];
        const cvt_idx *v = sv->v + 3 * k;
        for (int e = 0; e < 3; e++) {
            dt->vert_tri[v[e]] = t;
            cvt_idx o = sv->a[3 * k + e];
            if (o == sv->s[0] || o == sv->s[1]) continue;
            cvt_idx *ov = dt->tri_v + 3 * (size_t)o, *oa = dt->tri_adj + 3 * (size_t)o;
            for (int j = 0; j < 3; j++)
                if (ov[NXT(j)] == v[PRV(e)] && ov[PRV(j)] == v[NXT(e)]) oa[j] = t;
        }
    }
}

/* A move (see above): flips edge i of t, then, with depth > 1 left, tries
 * each outer edge of the two new triangles in turn.  `before` and `after`
 * sum the costs of the triangles the flips so far took away and made (a
 * triangle made and flipped again counts on both sides, which cancels).
 * Keeps the sequence (*kept) when the potential falls, and puts the new
 * triangles on the list; else undoes the flip. */
static cvt_status linf_move(cvt_dt *dt, linf_settle_state *ss, cvt_idx t, int i,
                            double before, double after, int depth, int *kept)
{
    linf_flip_state *fs = ss->fs;
    *kept = 0;
    if (!fs->budget || !ss->effort || !linf_can_flip(dt, fs->nt, t, i)) return CVT_OK;
    cvt_idx n = dt->tri_adj[3 * (size_t)t + i];
    double b0, b1, c0, c1;
    CVT_TRY(linf_cost(dt, ss, t, &b0));
    CVT_TRY(linf_cost(dt, ss, n, &b1));
    linf_saved sv;
    linf_save(dt, t, n, &sv);
    flip(dt, t, i); /* t = (a, b, d), n = (a, d, c) */
    dt->stats.flips++;
    fs->budget--, ss->effort--;
    CVT_TRY(linf_cost(dt, ss, t, &c0));
    CVT_TRY(linf_cost(dt, ss, n, &c1));
    before += b0 + b1, after += c0 + c1;
    if (ss->spent) {
        /* the costs are not all known: no decision */
    } else if (after < before * (1.0 - 0x1p-30)) {
        *kept = 1;
    } else if (depth > 1) {
        /* the outer edges: t's local 0 and 2, n's local 0 and 1 */
        const cvt_idx qs[4] = {t, t, n, n};
        const int es[4] = {0, 2, 0, 1};
        for (int k = 0; k < 4 && !*kept; k++)
            CVT_TRY(linf_move(dt, ss, qs[k], es[k], before, after, depth - 1, kept));
    }
    if (*kept && !ss->spent) {
        CVT_TRY(linf_candidate(dt, ss, t));
        return linf_candidate(dt, ss, n);
    }
    *kept = 0;
    linf_restore(dt, &sv);
    fs->budget++; /* the budget counts the flips kept */
    return CVT_OK;
}

/* The fallback of the settling pass, where no move lowers the potential:
 * for an edge (a, b) of the bad triangle t, a triangle (a, b, p) on t's
 * side that is not bad (a circumsquare and nothing strictly inside its
 * region) is forced into the triangulation, by flipping the edges that
 * cross (b, p) and then (p, a), or (a, p) and then (p, b) (Sloan's edge
 * insertion: a crossing edge whose quadrilateral is strictly convex is
 * flipped until none crosses; no vertex may lie on the segment).  The flips
 * are journaled, kept when they lower the potential over the slots they
 * touched, and undone otherwise.  The apexes p: the vertices on t's side
 * in the box around (a, b) grown by the side of t's square (the apex of
 * every smaller square through a and b lies there), tried in the order of
 * their squares, smaller than t's.  At most LINF_FORCE flips a try,
 * LINF_APEX apexes gathered and LINF_TRIES looked at, per edge. */
enum { LINF_FORCE = 160, LINF_APEX = 256, LINF_TRIES = 64 };

typedef struct linf_journal {
    size_t n, nt;
    linf_saved sv[LINF_FORCE];
    cvt_idx touched[2 * LINF_FORCE];
    double before; /* the cost of the touched slots' first triangles */
} linf_journal;

static cvt_status linf_touch(cvt_dt *dt, linf_settle_state *ss, linf_journal *jr, cvt_idx s)
{
    if (!linf_charge(ss, jr->nt + 1)) return CVT_OK;
    for (size_t k = 0; k < jr->nt; k++)
        if (jr->touched[k] == s) return CVT_OK;
    double c;
    CVT_TRY(linf_cost(dt, ss, s, &c));
    jr->before += c;
    jr->touched[jr->nt++] = s;
    return CVT_OK;
}

/* Makes (u, w) an edge; *ok = 0 when it cannot (a vertex on the segment,
 * or the flip bound).  *ut: a slot at u, kept up to date. */
static cvt_status linf_force_edge(cvt_dt *dt, linf_settle_state *ss, linf_journal *jr,
                                  cvt_idx u, cvt_idx w, cvt_idx *ut, int *ok)
{
    const double *pu = P(dt, u), *pw = P(dt, w);
    size_t nt = ss->fs->nt;
    *ok = 0;
    for (;;) {
        /* the triangle at u whose angle holds the direction to w */
        cvt_idx s = *ut;
        int k = -1;
        for (size_t steps = 0; steps < nt; steps++) {
            if ((size_t)s >= nt || !linf_visit(ss)) return CVT_OK;
            const cvt_idx *v = dt->tri_v + 3 * (size_t)s;
            k = v[0] == u ? 0 : v[1] == u ? 1 : 2;
            cvt_idx v1 = v[NXT(k)], v2 = v[PRV(k)];
            if (v1 == w || v2 == w) {
                *ok = 1;
                return CVT_OK;
            }
            int o1 = cvt_orient2d(pu, P(dt, v1), pw, &dt->stats.pred);
            int o2 = cvt_orient2d(pu, P(dt, v2), pw, &dt->stats.pred);
            if ((o1 == 0 && strictly_between(pu, pw, P(dt, v1))) ||
                (o2 == 0 && strictly_between(pu, pw, P(dt, v2))))
                return CVT_OK;
            if (o1 >= 0 && o2 < 0) break;
            s = dt->tri_adj[3 * (size_t)s + NXT(k)]; /* on around u */
            if (s == *ut) return CVT_OK;
        }
        /* walk along the segment; flip the first crossing edge that can */
        cvt_idx cs = s;
        int ce = k, flipped = 0;
        for (size_t steps = 0; steps < nt && !flipped; steps++) {
            if (!linf_visit(ss)) return CVT_OK;
            if (linf_can_flip(dt, nt, cs, ce)) {
                if (jr->n == LINF_FORCE || !ss->fs->budget || !ss->effort) return CVT_OK;
                cvt_idx n = dt->tri_adj[3 * (size_t)cs + ce];
                CVT_TRY(linf_touch(dt, ss, jr, cs));
                CVT_TRY(linf_touch(dt, ss, jr, n));
                linf_save(dt, cs, n, &jr->sv[jr->n++]);
                flip(dt, cs, ce);
                dt->stats.flips++;
                ss->fs->budget--, ss->effort--;
                if (*ut == cs || *ut == n) {
                    const cvt_idx *v = dt->tri_v + 3 * (size_t)cs;
                    *ut = (v[0] == u || v[1] == u || v[2] == u) ? cs : n;
                }
                flipped = 1;
                break;
            }
            cvt_idx n = dt->tri_adj[3 * (size_t)cs + ce];
            if ((size_t)n >= nt) return CVT_OK;
            int j = back_index(dt, n, cs);
            const cvt_idx *nv = dt->tri_v + 3 * (size_t)n;
            cvt_idx q = nv[j];
            if (q == w) return CVT_OK; /* crossed only by edges that cannot flip */
            int o = cvt_orient2d(pu, pw, P(dt, q), &dt->stats.pred);
            if (o == 0) return CVT_OK;
            /* n = (q, x, y) with the crossed edge x-y: leave through the
             * edge between q and the vertex on the other side of the line */
            cvt_idx x = nv[NXT(j)];
            int ox = cvt_orient2d(pu, pw, P(dt, x), &dt->stats.pred);
            cs = n;
            ce = (ox > 0) == (o > 0) ? NXT(j) : PRV(j);
        }
        if (!flipped) return CVT_OK;
    }
}

/* Undoes the journal's flips, last first. */
static void linf_undo(cvt_dt *dt, linf_settle_state *ss, linf_journal *jr)
{
    ss->fs->budget += jr->n;
    while (jr->n) linf_restore(dt, &jr->sv[--jr->n]);
}

/* The vertices on t's side of its edge i, in the box around the edge grown
 * by s on every side (the triangles meeting it are searched as in
 * linf_holds), at most LINF_APEX of them, into cand. */
static cvt_status linf_apexes(cvt_dt *dt, linf_settle_state *ss, cvt_idx t, int i, double s,
                              cvt_idx *cand, size_t *pnc)
{
    const cvt_idx *tv = dt->tri_v + 3 * (size_t)t;
    cvt_idx a = tv[NXT(i)], b = tv[PRV(i)];
    const double *pa = P(dt, a), *pb = P(dt, b);
    double tol = 0x1p-40 * (fabs(pa[0]) + fabs(pa[1]) + s);
    double x0 = min_d(pa[0], pb[0]) - s - tol, x1 = max_d(pa[0], pb[0]) + s + tol;
    double y0 = min_d(pa[1], pb[1]) - s - tol, y1 = max_d(pa[1], pb[1]) + s + tol;
    uint8_t *nflip = ss->fs->nflip;
    size_t nt = ss->fs->nt, base = ss->work, end = base, nc = 0;
    if (end + 1 > dt->cap_stack) CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
    dt->stack[end++] = t;
    nflip[t] |= LINF_SEEN;
    for (size_t k = base; k < end && nc < LINF_APEX && linf_visit(ss); k++) {
        cvt_idx st = dt->stack[k];
        const cvt_idx *w = dt->tri_v + 3 * (size_t)st;
        for (int j = 0; j < 3 && nc < LINF_APEX; j++) {
            cvt_idx u = w[j];
            const double *pu = P(dt, u);
            if (u == a || u == b || pu[0] <= x0 || pu[0] >= x1 || pu[1] <= y0 || pu[1] >= y1)
                continue;
            if (!linf_charge(ss, nc + 1)) break;
            size_t q = 0;
            while (q < nc && cand[q] != u) q++;
            if (q == nc && cvt_orient2d(pa, pb, pu, &dt->stats.pred) > 0) cand[nc++] = u;
        }
        for (int j = 0; j < 3; j++) {
            cvt_idx nb = dt->tri_adj[3 * (size_t)st + j];
            if ((size_t)nb >= nt || (nflip[nb] & LINF_SEEN)) continue;
            const double *e0 = P(dt, w[NXT(j)]), *e1 = P(dt, w[PRV(j)]);
            if (max_d(e0[0], e1[0]) <= x0 || min_d(e0[0], e1[0]) >= x1 ||
                max_d(e0[1], e1[1]) <= y0 || min_d(e0[1], e1[1]) >= y1)
                continue;
            if (end + 1 > dt->cap_stack) CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
            nflip[nb] |= LINF_SEEN;
            dt->stack[end++] = nb;
        }
    }
    for (size_t k = base; k < end; k++) nflip[dt->stack[k]] &= (uint8_t)~LINF_SEEN;
    *pnc = nc;
    return CVT_OK;
}

/* Forces the triangle with the edge u-w of t and the apex p in: the
 * edge u-p first (t is a slot at u), then p-w.  Keeps the flips when the
 * potential falls over the slots they touched (*kept), else undoes them. */
static cvt_status linf_force_tri(cvt_dt *dt, linf_settle_state *ss, cvt_idx t, cvt_idx u,
                                 cvt_idx w, cvt_idx p, int *kept)
{
    linf_journal jr;
    jr.n = jr.nt = 0;
    jr.before = 0.0;
    cvt_idx ut = t;
    int ok;
    *kept = 0;
    CVT_TRY(linf_force_edge(dt, ss, &jr, u, p, &ut, &ok));
    if (ok) {
        /* a slot at p: around u, to the edge u-p just made */
        cvt_idx pt = ut;
        for (size_t steps = 0; steps < ss->fs->nt; steps++) {
            if (!linf_visit(ss)) {
                ok = 0;
                break;
            }
            const cvt_idx *v = dt->tri_v + 3 * (size_t)pt;
            if (v[0] == p || v[1] == p || v[2] == p) break;
            int k = v[0] == u ? 0 : v[1] == u ? 1 : 2;
            pt = dt->tri_adj[3 * (size_t)pt + NXT(k)];
            if ((size_t)pt >= ss->fs->nt || pt == ut) {
                ok = 0;
                break;
            }
        }
        if (ok) CVT_TRY(linf_force_edge(dt, ss, &jr, p, w, &pt, &ok));
    }
    double after = 0.0;
    for (size_t k = 0; ok && k < jr.nt; k++) {
        double c;
        CVT_TRY(linf_cost(dt, ss, jr.touched[k], &c));
        after += c;
    }
    if (ok && jr.n && !ss->spent && after < jr.before * (1.0 - 0x1p-30)) {
        for (size_t k = 0; k < jr.nt; k++) CVT_TRY(linf_candidate(dt, ss, jr.touched[k]));
        *kept = 1;
    } else {
        linf_undo(dt, ss, &jr);
    }
    return CVT_OK;
}

static cvt_status linf_force(cvt_dt *dt, linf_settle_state *ss, cvt_idx t, int *kept)
{
    *kept = 0;
    const cvt_idx *v0 = dt->tri_v + 3 * (size_t)t;
    cvt_idx tv[3] = {v0[0], v0[1], v0[2]};
    double box[4];
    cvt_insquare_box(P(dt, tv[0]), P(dt, tv[1]), P(dt, tv[2]), box);
    double s_t = max_d(box[1] - box[0], box[3] - box[2]);
    cvt_idx cand[LINF_APEX];
    double side[LINF_APEX];
    for (int i = 0; i < 3 && !*kept; i++) {
        cvt_idx a = tv[NXT(i)], b = tv[PRV(i)];
        size_t nc;
        CVT_TRY(linf_apexes(dt, ss, t, i, s_t, cand, &nc));
        for (size_t q = 0; q < nc; q++) {
            cvt_insquare_box(P(dt, a), P(dt, b), P(dt, cand[q]), box);
            side[q] = max_d(box[1] - box[0], box[3] - box[2]);
        }
        /* the good apexes in the order of their squares, LINF_TRIES
         * candidates looked at at most */
        for (int tries = 0; tries < LINF_TRIES && nc && !*kept && !ss->spent; tries++) {
            if (!linf_charge(ss, nc)) break;
            size_t m = 0;
            for (size_t q = 1; q < nc; q++)
                if (side[q] < side[m] || (side[q] == side[m] && ID(dt, cand[q]) < ID(dt, cand[m])))
                    m = q;
            if (side[m] >= s_t) break;
            cvt_idx best = cand[m];
            cand[m] = cand[nc - 1], side[m] = side[nc - 1], nc--;
            int holds;
            CVT_TRY(linf_holds_pts(dt, ss, a, b, best, t, &holds));
            if (holds != 0 || ss->spent) continue;
            /* b-p then p-a, or the other way round */
            CVT_TRY(linf_force_tri(dt, ss, t, b, a, best, kept));
            if (!*kept && !ss->spent) CVT_TRY(linf_force_tri(dt, ss, t, a, b, best, kept));
        }
    }
    return CVT_OK;
}

static cvt_status linf_settle(cvt_dt *dt, linf_flip_state *fs)
{
    size_t nt = fs->nt, total = dt->n_tri + dt->n_ghost, n = dt->n_points;
    /* the hull flags, one byte a vertex, after the flip counts in first_of
     * (4 (n + 1) bytes) */
    CVT_ASSERT(nt + n + 1 <= 4 * (n + 1));
    const double scale = dt->linf_effort > 0 ? dt->linf_effort : 1.0;
    const double effort = scale * (double)(LINF_EFFORT * nt + LINF_EFFORT_MIN);
    const double visits =
        scale * (double)(LINF_VISITS * nt + LINF_VISITS_MIN +
                         (nt < LINF_SMALL ? LINF_VISITS_SMALL * (LINF_SMALL - nt) : 0));
    linf_settle_state ss = {fs, fs->nflip + nt, 0,
                            effort < 0x1p62 ? (size_t)effort : (size_t)1 << 62,
                            visits < 0x1p62 ? (size_t)visits : (size_t)1 << 62, 0};
    memset(ss.hull, 0, n + 1);
    for (size_t g = nt; g < total; g++)
        ss.hull[dt->tri_v[3 * g]] = ss.hull[dt->tri_v[3 * g + 1]] = 1;
    /* the slots flagged so far go on the list (first clearing the flag
     * that linf_candidate sets) */
    for (size_t t = 0; t < nt; t++) {
        if (!(fs->nflip[t] & LINF_CAND)) continue;
        fs->nflip[t] &= (uint8_t)~LINF_CAND;
        CVT_TRY(linf_candidate(dt, &ss, (cvt_idx)t));
    }
    /* the triangles found bad that neither a move nor a forced edge
     * fixed: a later move may still replace them (the stress sets have
     * such triangles and end with none bad), so they are looked at again
     * at the end; one touching the hull may fill a pocket (see above) and
     * is left to cvt_dt_check_squares, which counts those apart */
    cvt_idx doubt[LINF_DOUBT];
    size_t nd = 0;
    int open = 0;
    for (int look = 0; look < 2; look++) {
        if (look == 1) {
            /* a second look, when the first ended with nothing left: every
             * interior triangle a flip made is searched (the flips test
             * only the edges they touch, and a triangle none of whose
             * apexes is in its square can still hold a point: on 2 of 300
             * sets of points on the two diagonals, moved by 1e-12, such
             * triangles stayed); one found bad goes on the list.  Flips
             * are few but on sets of shared coordinates: no measurable
             * cost on uniform points, lines or integer grids */
            if (ss.work || !fs->budget || !ss.effort || ss.spent) break;
            for (size_t t = 0; t < nt && !ss.spent; t++) {
                const cvt_idx *v = dt->tri_v + 3 * t;
                if (!(fs->nflip[t] & LINF_COUNT) || (ss.hull[v[0]] | ss.hull[v[1]] | ss.hull[v[2]]))
                    continue;
                double cost;
                CVT_TRY(linf_cost(dt, &ss, (cvt_idx)t, &cost));
                if (cost > 0) CVT_TRY(linf_candidate(dt, &ss, (cvt_idx)t));
            }
        }
        while (ss.work && fs->budget && ss.effort && !ss.spent) {
            cvt_idx t = dt->stack[--ss.work];
            fs->nflip[t] &= (uint8_t)~LINF_CAND;
            double cost;
            CVT_TRY(linf_cost(dt, &ss, t, &cost));
            int kept = 0;
            for (int i = 0; i < 3 && cost > 0 && !kept; i++)
                CVT_TRY(linf_move(dt, &ss, t, i, 0.0, 0.0, LINF_DEPTH, &kept));
            if (cost > 0 && !kept) CVT_TRY(linf_force(dt, &ss, t, &kept));
            const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
            if (cost > 0 && !kept && !(ss.hull[v[0]] | ss.hull[v[1]] | ss.hull[v[2]])) {
                if (nd < LINF_DOUBT) doubt[nd++] = t;
                else open = 2;
            }
        }
    }
    for (size_t k = 0; k < ss.work; k++) fs->nflip[dt->stack[k]] &= (uint8_t)~LINF_CAND;
    /* a bound reached (1): work left, or a move cut short (its triangle
     * is not known to be good); else a triangle it could not fix (2) */
    if (ss.work != 0 || !fs->budget || !ss.effort || ss.spent) open = 1;
    for (size_t k = 0; k < nd && !open; k++) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)doubt[k];
        if (ss.hull[v[0]] | ss.hull[v[1]] | ss.hull[v[2]]) continue; /* the slot was reused */
        double cost;
        CVT_TRY(linf_cost(dt, &ss, doubt[k], &cost));
        open = ss.spent ? 1 : cost > 0 ? 2 : 0;
    }
    dt->stats.linf_unsettled = open;
    return CVT_OK;
}

/* Rebuild when some triangles turned over.  The old triangulation is valid
 * at the old positions (dt->ipts), so vertices can be taken out there
 * exactly, and the rest repaired at the new positions:
 *   1. every finite triangle is tested at the new positions; one vertex of
 *      each turned-over triangle is taken out (at the old positions), and
 *      the triangles that this changes are tested in turn, until all are
 *      counter-clockwise;
 *   2. Lawson flips make the rest Delaunay at the new positions;
 *   3. the vertices taken out go back in by Bowyer-Watson insertion.
 * The result is the unique (perturbed) Delaunay triangulation, the same as a
 * fresh build.  In L-inf, step 2 flips only the hull convex, and after step
 * 3 the in-square flips and the global pass of a build (linf_flips) run on
 * the whole: the same guarantees as a build, but not the same triangles
 * (the L-inf triangulation depends on the order of work when squares tie or
 * flips cycle; it still depends on nothing else, so runs are repeatable).
 * Hull vertices are not taken out; a set that needs one (or
 * many vertices) is re-inserted whole. */

/* Index of v in triangle t (v known to be a vertex of t). */
static inline int local_of(const cvt_dt *dt, cvt_idx t, cvt_idx v)
{
    const cvt_idx *w = dt->tri_v + 3 * (size_t)t;
    return w[0] == v ? 0 : w[1] == v ? 1 : 2;
}

static cvt_status push_touched(cvt_dt *dt, size_t *nt, cvt_idx t)
{
    if (*nt + 1 > dt->cap_stack) CVT_TRY(reserve_stack(dt, 2 * dt->cap_stack + 64));
    dt->stack[(*nt)++] = t;
    return CVT_OK;
}

/* Takes the interior vertex v out of the triangulation, with the
 * predicates evaluated at the old positions `old`, where the triangulation
 * is valid and v's link polygon is star-shaped from v.  The link's edges
 * are flipped away while v has more than three neighbours: edge (v, c)
 * between the triangles (v, b, c) and (v, c, d) may go when b, c, d turn
 * left and v, b, d too (c is an ear of the link, cut off without leaving
 * v's kernel; Devillers 1999 shows one always exists when the link is in
 * general position).  Three neighbours a, b, c left: the three triangles
 * become (a, b, c).  The slots changed go on the touched list (dt->stack),
 * the two freed ones on the free list.  *nb: a former neighbour.
 * *done = 0: v is on the hull, or no ear was found (a degenerate link);
 * the triangulation is then still valid. */
static cvt_status remove_vertex(cvt_dt *dt, cvt_idx v, const double *old,
                                size_t *nt, cvt_idx *nb, int *done)
{
#define OLD(u) (old + 2 * (size_t)(u))
    const cvt_idx inf = CVT_DT_INF(dt);
    cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    *done = 0;
    cvt_idx t = dt->vert_tri[v], s = t;
    size_t deg = 0;
    do { /* around v counter-clockwise: (v, b, c), then across (v, c) */
        int i = local_of(dt, s, v);
        if (tv[3 * (size_t)s + NXT(i)] == inf || tv[3 * (size_t)s + PRV(i)] == inf)
            return CVT_OK;
        s = ta[3 * (size_t)s + NXT(i)];
        deg++;
        CVT_ASSERT(deg <= dt->n_points);
    } while (s != t);
    size_t miss = 0;
    while (deg > 3) {
        int i = local_of(dt, t, v);
        cvt_idx b = tv[3 * (size_t)t + NXT(i)], c = tv[3 * (size_t)t + PRV(i)];
        cvt_idx n = ta[3 * (size_t)t + NXT(i)];
        cvt_idx d = tv[3 * (size_t)n + PRV(local_of(dt, n, v))];
        if (cvt_orient2d(OLD(b), OLD(c), OLD(d), &dt->stats.pred) > 0 &&
            cvt_orient2d(OLD(v), OLD(b), OLD(d), &dt->stats.pred) > 0) {
            flip(dt, t, NXT(i)); /* t = (b, c, d), n = (b, d, v) */
            dt->stats.flips++;
            CVT_TRY(push_touched(dt, nt, t));
            CVT_TRY(push_touched(dt, nt, n));
            deg--;
            miss = 0;
        } else if (++miss >= deg) {
            return CVT_OK;
        }
        t = n;
    }
    /* t1 = (v, a, b), t2 = (v, b, c), t3 = (v, c, a) -> t1 = (a, b, c) */
    cvt_idx t1 = t;
    int i1 = local_of(dt, t1, v);
    cvt_idx a = tv[3 * (size_t)t1 + NXT(i1)], b = tv[3 * (size_t)t1 + PRV(i1)];
    cvt_idx o1 = ta[3 * (size_t)t1 + i1], t2 = ta[3 * (size_t)t1 + NXT(i1)];
    int i2 = local_of(dt, t2, v);
    cvt_idx c = tv[3 * (size_t)t2 + PRV(i2)];
    cvt_idx o2 = ta[3 * (size_t)t2 + i2], t3 = ta[3 * (size_t)t2 + NXT(i2)];
    int i3 = local_of(dt, t3, v);
    cvt_idx o3 = ta[3 * (size_t)t3 + i3];
    CVT_ASSERT(ta[3 * (size_t)t3 + NXT(i3)] == t1 && tv[3 * (size_t)t3 + PRV(i3)] == a);
    if (cvt_orient2d(OLD(a), OLD(b), OLD(c), &dt->stats.pred) <= 0) return CVT_OK;
    tv[3 * (size_t)t1] = a, tv[3 * (size_t)t1 + 1] = b, tv[3 * (size_t)t1 + 2] = c;
    ta[3 * (size_t)t1] = o2, ta[3 * (size_t)t1 + 1] = o3, ta[3 * (size_t)t1 + 2] = o1;
    ta[3 * (size_t)o2 + back_index(dt, o2, t2)] = t1;
    ta[3 * (size_t)o3 + back_index(dt, o3, t3)] = t1;
    dt->vert_tri[a] = dt->vert_tri[b] = dt->vert_tri[c] = t1;
    dt->vert_tri[v] = CVT_NONE;
    kill_tri(dt, t2);
    kill_tri(dt, t3);
    CVT_TRY(push_touched(dt, nt, t1));
    *nb = a;
    *done = 1;
    return CVT_OK;
#undef OLD
}

/* Step 1: takes out vertices until every finite triangle is
 * counter-clockwise at the new positions; dt->rm receives (vertex,
 * neighbour) pairs, *n_rm of them.  *ok = 0 when that fails or would take
 * out so many that re-inserting everything is cheaper. */
static cvt_status take_out_turned(cvt_dt *dt, size_t *n_rm, int *ok)
{
    const double *old = dt->ipts;
    size_t nt = 0, q = 0, r = 0, limit = dt->n_points / 16 + 8;
    size_t nf = dt->n_tri;
    *ok = 0;
    dt->n_free = 0;
    dt->free_head = CVT_NONE;
    /* every finite slot first, then the touched list as it grows */
    for (size_t k = 0;; k++) {
        cvt_idx t;
        if (k < nf) {
            t = (cvt_idx)k;
        } else {
            if (q == nt) break;
            t = dt->stack[q++];
        }
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        if (v[0] == DEAD) continue;
        if (cvt_orient2d(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), &dt->stats.pred) > 0)
            continue;
        if (r >= limit) return CVT_OK;
        cvt_idx w[3] = {v[0], v[1], v[2]}, nb = CVT_NONE;
        int done = 0;
        for (int j = 0; j < 3 && !done; j++)
            CVT_TRY(remove_vertex(dt, w[j], old, &nt, &nb, &done));
        if (!done) return CVT_OK;
        CVT_TRY(CVT_GROW(dt->alloc, dt->rm, dt->cap_rm, 2 * (r + 1)));
        for (int j = 0; j < 3; j++)
            if (dt->vert_tri[w[j]] == CVT_NONE) dt->rm[2 * r] = w[j];
        dt->rm[2 * r + 1] = nb;
        r++;
    }
    *n_rm = r;
    *ok = 1;
    return CVT_OK;
}

/* Steps 1-3 (see above).  *done = 0: re-insert everything instead. */
static cvt_status repair_moved(cvt_dt *dt, int *done)
{
    size_t n_tri0 = dt->n_tri, n_ghost0 = dt->n_ghost, n_rm = 0;
    int ok = 0, ghost_flips = 0;
    *done = 0;
    CVT_TRY(take_out_turned(dt, &n_rm, &ok));
    if (!ok) return CVT_OK;
    CVT_TRY(repair(dt, &ghost_flips));
    cvt_idx g = find_ghost(dt, n_tri0);
    if (g == CVT_NONE || !hull_ok(dt, g)) return CVT_OK;
    if (n_rm) {
        /* insertion appends after n_tri + n_ghost: all slots count as
         * finite meanwhile, and the dead ones are filled first */
        dt->n_tri = n_tri0 + n_ghost0;
        dt->n_ghost = 0;
        dt->keep_hints = 1;
        dt->hull_touched = 0;
        cvt_idx hint = g;
        uint32_t rnd = 0x2545f491u;
        for (size_t k = 0; k < n_rm; k++) {
            cvt_idx nb = dt->rm[2 * k + 1];
            if (dt->vert_tri[nb] != CVT_NONE) hint = dt->vert_tri[nb];
            CVT_TRY(insert_point(dt, dt->rm[2 * k], &hint, &rnd));
        }
        dt->keep_hints = 0;
        /* a moved point that landed on another one: start afresh */
        if (dt->stats.n_duplicates || dt->n_free || dt->n_tri != n_tri0 + n_ghost0)
            return CVT_OK;
        dt->n_tri = n_tri0;
        dt->n_ghost = n_ghost0;
        if (dt->hull_touched) ghost_flips = 1;
    }
    if (ghost_flips) compact(dt, 1);
    dt->stats.n_reinserted = n_rm;
    *done = 1;
    return CVT_OK;
}

cvt_status cvt_dt_rebuild(cvt_dt *dt, const double *xy)
{
    if (!dt->built) return CVT_ERR_INPUT;
    size_t n = dt->n_points;
    double box[4];
    dt->built = 0;
    CVT_TRY(validate(xy, n, box));
    dt->xy = xy;
    dt->cur = xy;
    dt->ids = NULL;
    size_t dups = dt->stats.n_duplicates;
    reset_stats(dt, n);
    if (dups == 0) {
        double t0 = cvt_now();
        int done = 0;
        CVT_TRY(repair_moved(dt, &done));
        if (done && dt->norm == CVT_NORM_LINF) CVT_TRY(linf_flips(dt, 0));
        dt->stats.t_repair = cvt_now() - t0;
        if (done) {
            memcpy(dt->ipts, xy, 2 * n * sizeof *dt->ipts);
            dt->stats.n_tri = dt->n_tri;
            dt->stats.n_hull = dt->n_ghost;
            dt->stats.repaired = 1;
            dt->built = 1;
            return dt->stats.linf_unsettled == 2 ? linf_reinsert(dt) : CVT_OK;
        }
        dt->stats.n_reinserted = 0;
        dt->stats.n_duplicates = 0;
    }
    CVT_TRY(insert_all(dt, 0));
    return dt->stats.linf_unsettled == 2 ? linf_reinsert(dt) : CVT_OK;
}

/* ------------------------------------------------------------------ */
/* full check */

#define FAIL(...)                                                              \
    do {                                                                       \
        if (why && why_len) snprintf(why, why_len, __VA_ARGS__);               \
        return CVT_ERR_INTERNAL;                                               \
    } while (0)

cvt_status cvt_dt_check(const cvt_dt *dt, char *why, size_t why_len)
{
    if (!dt->built) FAIL("not built");
    const cvt_idx inf = CVT_DT_INF(dt);
    size_t nt = dt->n_tri, total = dt->n_tri + dt->n_ghost;
    cvt_pred_counts k = {0};
    for (size_t t = 0; t < total; t++) {
        const cvt_idx *v = dt->tri_v + 3 * t, *a = dt->tri_adj + 3 * t;
        int ghost = (t >= nt);
        for (int i = 0; i < 3; i++) {
            if (v[i] > inf) FAIL("triangle %zu: vertex %u out of range", t, v[i]);
            if (v[i] == inf && (!ghost || i != 2))
                FAIL("triangle %zu: infinite vertex at local %d", t, i);
            if (v[i] != inf && dt->dup_of[v[i]] != v[i])
                FAIL("triangle %zu uses merged duplicate %u", t, v[i]);
            if (a[i] >= total) FAIL("triangle %zu: neighbour out of range", t);
            const cvt_idx *b = dt->tri_adj + 3 * (size_t)a[i];
            const cvt_idx *w = dt->tri_v + 3 * (size_t)a[i];
            int j = b[0] == t ? 0 : b[1] == t ? 1 : b[2] == t ? 2 : -1;
            if (j < 0) FAIL("triangle %zu: neighbour %u does not point back", t, a[i]);
            /* the shared edge, traversed the other way */
            if (w[NXT(j)] != v[PRV(i)] || w[PRV(j)] != v[NXT(i)])
                FAIL("triangles %zu and %u disagree on their edge", t, a[i]);
        }
        if (!ghost && cvt_orient2d(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]), &k) <= 0)
            FAIL("triangle %zu (%u %u %u) is not counter-clockwise", t, v[0], v[1], v[2]);
    }
    /* Euler: a triangulated disk with V vertices, h on the hull:
     * finite triangles = 2V - h - 2 */
    size_t V = 0;
    for (size_t i = 0; i < dt->n_points; i++) V += dt->dup_of[i] == i;
    if (nt != 2 * V - dt->n_ghost - 2)
        FAIL("Euler: %zu triangles, %zu vertices, %zu hull edges", nt, V, dt->n_ghost);
    /* every vertex is used */
    for (size_t i = 0; i < dt->n_points; i++) {
        if (dt->dup_of[i] != i) continue;
        cvt_idx t = dt->vert_tri[i];
        if (t >= total) FAIL("vertex %zu has no triangle", i);
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        if (v[0] != i && v[1] != i && v[2] != i) FAIL("vertex %zu: bad hint", i);
    }
    /* hull convex (not reflex; collinear only with the middle one between) */
    for (size_t g = nt; g < total; g++) {
        cvt_idx a = dt->tri_v[3 * g], b = dt->tri_v[3 * g + 1];
        cvt_idx c = dt->tri_v[3 * (size_t)dt->tri_adj[3 * g] + 1];
        int o = cvt_orient2d(P(dt, c), P(dt, b), P(dt, a), &k);
        if (o < 0 || (o == 0 && !strictly_between(P(dt, c), P(dt, a), P(dt, b))))
            FAIL("hull is not convex at vertex %u", b);
    }
    /* local Delaunay test across every interior edge, exact */
    for (size_t t = 0; t < nt; t++) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        for (int i = 0; i < 3; i++) {
            cvt_idx nb = dt->tri_adj[3 * t + i];
            if (nb >= nt) continue;
            cvt_idx d = dt->tri_v[3 * (size_t)nb + back_index(dt, nb, (cvt_idx)t)];
            int bad;
            if (dt->norm == CVT_NORM_L2)
                bad = cvt_incircle_sos(P(dt, v[0]), P(dt, v[1]), P(dt, v[2]),
                                       P(dt, d), v[0], v[1], v[2], d, &k) > 0;
            else
                bad = 0; /* L-inf emptiness is checked by the tests, where a
                            circumsquare exists */
            if (bad) FAIL("edge of triangle %zu opposite %u is not Delaunay", t, v[i]);
        }
    }
    return CVT_OK;
}

/* The search of cvt_dt_check_squares; with pts, also the first points
 * found strictly inside the square of a triangle off the hull, each once,
 * up to max_pts of them (*n_pts). */
static cvt_status squares_search(const cvt_dt *dt, size_t *holding, size_t *on_hull, cvt_idx *pts,
                                 size_t max_pts, size_t *n_pts, char *why, size_t why_len)
{
    *holding = 0;
    if (on_hull) *on_hull = 0;
    if (n_pts) *n_pts = 0;
    if (why && why_len) why[0] = 0;
    const size_t n = dt->n_points, nt = dt->n_tri, total = nt + dt->n_ghost;
    const double *xy = dt->xy;
    /* a grid of about one point a bucket over the points' box */
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        x0 = fmin(x0, xy[2 * i]), x1 = fmax(x1, xy[2 * i]);
        y0 = fmin(y0, xy[2 * i + 1]), y1 = fmax(y1, xy[2 * i + 1]);
    }
    size_t side = (size_t)sqrt((double)n) + 1, nb = side * side;
    const double ix = x1 > x0 ? (double)side / (x1 - x0) : 0, iy = y1 > y0 ? (double)side / (y1 - y0) : 0;
    cvt_idx *start = cvt_alloc(dt->alloc, (nb + 1) * sizeof *start);
    cvt_idx *ids = cvt_alloc(dt->alloc, (n ? n : 1) * sizeof *ids);
    unsigned char *hull = cvt_alloc(dt->alloc, n + 1);
    if (!start || !ids || !hull) {
        cvt_free(dt->alloc, start), cvt_free(dt->alloc, ids), cvt_free(dt->alloc, hull);
        return CVT_ERR_NOMEM;
    }
#define BX(x) ((size_t)fmin((double)(side - 1), fmax(0.0, ((x) - x0) * ix)))
#define BY(y) ((size_t)fmin((double)(side - 1), fmax(0.0, ((y) - y0) * iy)))
    memset(start, 0, (nb + 1) * sizeof *start);
    for (size_t i = 0; i < n; i++)
        if (dt->dup_of[i] == i) start[BY(xy[2 * i + 1]) * side + BX(xy[2 * i]) + 1]++;
    for (size_t b = 0; b < nb; b++) start[b + 1] += start[b];
    for (size_t i = 0; i < n; i++)
        if (dt->dup_of[i] == i) ids[start[BY(xy[2 * i + 1]) * side + BX(xy[2 * i])]++] = (cvt_idx)i;
    for (size_t b = nb; b > 0; b--) start[b] = start[b - 1];
    start[0] = 0;
    memset(hull, 0, n + 1);
    for (size_t g = nt; g < total; g++) hull[dt->tri_v[3 * g]] = hull[dt->tri_v[3 * g + 1]] = 1;
    for (size_t t = 0; t < nt; t++) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        const int touches = hull[v[0]] | hull[v[1]] | hull[v[2]];
        const double *a = xy + 2 * (size_t)v[0], *b = xy + 2 * (size_t)v[1], *c = xy + 2 * (size_t)v[2];
        double box[4];
        int rounded;
        if (!cvt_insquare_region(a, b, c, box, &rounded)) continue;
        /* the search box a little larger than the region (some of its sides
         * are rounded); the exact test decides */
        const double m = 4 * DBL_EPSILON * (fabs(box[0]) + fabs(box[1]) + fabs(box[2]) + fabs(box[3]));
        const double lx = box[0] - m, hx = box[1] + m, ly = box[2] - m, hy = box[3] + m;
        int found = 0;
        cvt_idx inside = CVT_NONE;
        for (size_t by = BY(ly), by1 = BY(hy); by <= by1 && !found; by++)
            for (size_t q = start[by * side + BX(lx)], q1 = start[by * side + BX(hx) + 1]; q < q1; q++) {
                const cvt_idx i = ids[q];
                const double *d = xy + 2 * (size_t)i;
                if (!(d[0] > lx && d[0] < hx && d[1] > ly && d[1] < hy)) continue;
                if (i == v[0] || i == v[1] || i == v[2] || cvt_insquare_strict(a, b, c, d) <= 0) continue;
                if (!*holding && why && why_len)
                    snprintf(why, why_len, "triangle %zu (%u %u %u%s): point %u lies inside its square",
                             t, v[0], v[1], v[2], touches ? ", on the hull" : "", i);
                found = 1, inside = i;
                break;
            }
        *holding += (size_t)found;
        if (on_hull) *on_hull += (size_t)(found & touches);
        if (pts && found && !touches && *n_pts < max_pts) {
            int seen = 0;
            for (size_t k = 0; k < *n_pts; k++) seen |= pts[k] == inside;
            if (!seen) pts[(*n_pts)++] = inside;
        }
    }
#undef BX
#undef BY
    cvt_free(dt->alloc, start), cvt_free(dt->alloc, ids), cvt_free(dt->alloc, hull);
    return CVT_OK;
}

cvt_status cvt_dt_check_squares(const cvt_dt *dt, size_t *holding, size_t *on_hull, char *why,
                                size_t why_len)
{
    *holding = 0;
    if (on_hull) *on_hull = 0;
    if (why && why_len) why[0] = 0;
    if (!dt->built) FAIL("not built");
    if (dt->norm != CVT_NORM_LINF) return CVT_ERR_INPUT;
    return squares_search(dt, holding, on_hull, NULL, 0, NULL, why, why_len);
}

/* L-inf, after a build or a rebuild whose settling pass left a triangle
 * off the hull holding a point that it could not fix (stats.linf_unsettled
 * == 2; points on 45-degree lines moved by about 1e-12 had such slivers
 * between the lines, which no short flip sequence undoes): each point found
 * strictly inside such a triangle's square (squares_search, up to
 * LINF_REINSERT of them) is taken out (remove_vertex) and put back
 * (insert_point, as a rebuild does), whose cavity takes every triangle
 * whose square holds it, the bad ones included; then the passes run again
 * (linf_flips).  Up to LINF_REINSERT_ROUNDS rounds while the flag stays 2.
 * It runs only then, so other sets are not touched; on 6000 fuzz sets it
 * left no triangle off the hull holding a point.  When the slot
 * bookkeeping of the reinsertion does not come out even (a point that
 * cannot be taken out is skipped; one that lands on another cannot
 * happen, the points are the same), the triangulation is built afresh,
 * as it was, flag and all. */
enum { LINF_REINSERT = 256, LINF_REINSERT_ROUNDS = 4 };

static cvt_status linf_reinsert(cvt_dt *dt)
{
    for (int round = 0; round < LINF_REINSERT_ROUNDS && dt->stats.linf_unsettled == 2; round++) {
        cvt_idx pts[LINF_REINSERT];
        size_t np = 0, held, on_hull;
        CVT_TRY(squares_search(dt, &held, &on_hull, pts, LINF_REINSERT, &np, NULL, 0));
        if (held == on_hull) {
            dt->stats.linf_unsettled = 0; /* what it could not fix went since */
            break;
        }
        const size_t n_tri0 = dt->n_tri, n_ghost0 = dt->n_ghost;
        dt->n_free = 0;
        dt->free_head = CVT_NONE;
        size_t touched = 0, r = 0;
        for (size_t k = 0; k < np; k++) {
            cvt_idx nb = CVT_NONE;
            int done = 0;
            CVT_TRY(remove_vertex(dt, pts[k], dt->ipts, &touched, &nb, &done));
            if (!done) continue;
            CVT_TRY(CVT_GROW(dt->alloc, dt->rm, dt->cap_rm, 2 * (r + 1)));
            dt->rm[2 * r] = pts[k], dt->rm[2 * r + 1] = nb;
            r++;
        }
        if (!r) break;
        /* as repair_moved: every slot counts as finite while the points go
         * back, the freed ones filled first */
        dt->n_tri = n_tri0 + n_ghost0;
        dt->n_ghost = 0;
        dt->keep_hints = 1;
        dt->hull_touched = 0;
        uint32_t rnd = 0x2545f491u;
        for (size_t k = 0; k < r; k++) {
            cvt_idx hint = dt->vert_tri[dt->rm[2 * k + 1]];
            if (hint == CVT_NONE) hint = 0;
            CVT_TRY(insert_point(dt, dt->rm[2 * k], &hint, &rnd));
        }
        dt->keep_hints = 0;
        if (dt->stats.n_duplicates || dt->n_free || dt->n_tri != n_tri0 + n_ghost0) {
            dt->stats.n_duplicates = 0;
            return insert_all(dt, 0);
        }
        dt->n_tri = n_tri0;
        dt->n_ghost = n_ghost0;
        if (dt->hull_touched) compact(dt, 1);
        CVT_TRY(linf_flips(dt, 0));
        dt->stats.n_reinserted += r;
    }
    return CVT_OK;
}
