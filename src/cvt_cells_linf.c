/* cvt_cells_linf: L-infinity Voronoi cells (source 1), clipped to a convex
 * domain.  See cvt_cells.h for the output contract.
 *
 * The diagram.  The L-infinity bisector of two generators a, b is a polyline
 * of up to three pieces: with |dx| > |dy| (d = b - a) a vertical segment on
 * x = (ax + bx) / 2, |y - (ay + by) / 2| <= (|dx| - |dy|) / 2, continued at
 * both ends by parallel 45-degree rays; |dy| > |dx| is the same turned by a
 * quarter; |dx| = |dy| gives one 45-degree line.  Aligned pairs (ax = bx or
 * ay = by) have a two-dimensional equidistant set; their bisector is by rule
 * the L2 bisector, the line halfway between them (as in CGAL's L-infinity
 * Voronoi diagram).  That is the Voronoi diagram of the distance compared
 * lexicographically, first in L-infinity, then in L2, so it partitions the
 * plane, and every dominance region D_ab = { y : y is not farther from a }
 * is star-shaped about a.
 *
 * Pieces are stored as half-planes n.v <= c holding a (outward normal n,
 * components in {-1, 0, 1}, so |n| is 1 or sqrt 2 and nothing is
 * normalised), in counter-clockwise order about a.  Of the two bends one is
 * convex and one reflex (the rays are parallel), so D_ab = H0 n (H1 u H2)
 * when the first bend is convex, (H0 u H1) n H2 otherwise: a half-plane
 * clip, then the removal of one convex wedge at the reflex bend.
 *
 * Construction.  Cell i is the domain polygon, relative to x_i, cut by D_ij
 * for every generator j with |x_j - x_i| <= 2R, R the current L-inf reach
 * of the polygon (radius of security: a farther generator cannot take any
 * of it, see ring_cut and cell_of).  The candidates come from the
 * triangulation, which here need only be a valid triangulation of the
 * points, not an L-inf Delaunay one (tests/test_cells_linf.c measures how
 * far it is from that):
 *   1. the 1-ring of i: almost always the whole answer.  Its polygon is
 *      read off the fan (circumsquare centres joined by the bisector
 *      pieces, see dual_cell) and checked to be the ring's intersection;
 *      a fan that fails (not L-inf Delaunay there, ties, the domain's
 *      boundary) is clipped instead, nearest neighbour first;
 *   2. the certificate: the generators of the grid's buckets (or, where
 *      they are too crowded, those a flood over triangles from i's fan
 *      finds: it crosses every triangle whose bounding box meets the
 *      square |y - x_i| <= 2R, and reaches every vertex of that square,
 *      whatever the triangulation, cell_of says why) that may take a part
 *      of the cell cut it too.
 * The fast path (dual_fast), taken by nearly every cell of an L-inf
 * Delaunay triangulation: when every triangle of the fan has a unique
 * circumsquare that holds no generator but its own three (made for every
 * triangle first, with its centre, for the three cells that read it:
 * proved for whole regions at once by a local certificate, certify, with
 * a scan of the grid, tri_square, only where it fails or gives up), the
 * fan's polygon needs only its own checks (dual_poly):
 * the squares' emptiness stands for both inside_all's ring test and the
 * certificate.
 * The fans are walked four at a time ahead of their cells (walk_fans).
 * Cells are made in the triangulation's insertion (Hilbert) order, so the
 * vertices and triangles a cell reads were mostly read by the cell before:
 * generators numbered at random are renumbered so first (renumber: their
 * coordinates, first triangles and the triangles' vertices), their cells
 * made in that numbering and moved into generator order at the end;
 * generators that are numbered along a curve already (the Lloyd engine's)
 * are walked in their own order and their cells written in place.
 * On threads (cvt_cells_set_threads) every phase is cut into fixed pieces
 * shared out among them, with the same cells bit for bit (build_threaded).
 *
 * Each vertex is classified once per line with a tolerance scaled to the
 * domain (tol, times |n| for a line of normal n); values within it are
 * snapped onto the line so every edge sees one answer (see test_cells
 * shared coordinates, where wedge entries on a vertex lying on a line
 * mattered).  Vertices closer than tol are merged as they are emitted.
 * Decisions on input points (aligned or not, |dx| against |dy|) are exact
 * comparisons (cvt_cmp_diff); computed points only feed the output.
 */
#include "cvt_cells.h"

#include <float.h>
#include <math.h>
#include <string.h>

#define NXT(i) ((i) == 2 ? 0 : (i) + 1)
#define SQRT2 1.4142135623730951

/* The bisector of (a, b) as seen from a: np pieces (1 or 3), np - 1 bends. */
typedef struct chain {
    int np;
    double nx[3], ny[3], c[3];
    double sc[3]; /* |n| of each piece: 1 or sqrt 2 */
    double bx[2], by[2];
    int reflex; /* index of the reflex bend (0 or 1) when np == 3 */
} chain;

static inline int sgn_diff(double a, double b) { return (a > b) - (a < b); }

/* The bisector of a and b, owned by a, in coordinates relative to (ox, oy).
 * With (ox, oy) = (0, 0) the bends are the same bits for (a, b) and (b, a).
 * at_a: (ox, oy) is a itself, so a - (ox, oy) is +0 exactly (generators
 * are finite), which the compiler may then fold (see chain_at). */
static inline __attribute__((always_inline)) void chain_body(const double *a, const double *b,
                                                             double ox, double oy, int at_a,
                                                             chain *ch)
{
    double ax = at_a ? 0.0 : a[0] - ox, ay = at_a ? 0.0 : a[1] - oy;
    double bx = b[0] - ox, by = b[1] - oy;
    double mx = 0.5 * ax + 0.5 * bx, my = 0.5 * ay + 0.5 * by;
    int sx = sgn_diff(b[0], a[0]), sy = sgn_diff(b[1], a[1]);
    double fx = sx, fy = sy;
    int w = 0;
    if (sx != 0 && sy != 0) {
        /* sign(|bx - ax| - |by - ay|), exact: rounded differences that
         * differ already order the exact ones (rounding is monotone) */
        double u = sx > 0 ? b[0] - a[0] : a[0] - b[0], v = sy > 0 ? b[1] - a[1] : a[1] - b[1];
        w = u != v ? (u > v ? 1 : -1)
                   : cvt_cmp_diff(sx > 0 ? b[0] : a[0], sx > 0 ? a[0] : b[0], sy > 0 ? b[1] : a[1],
                                  sy > 0 ? a[1] : b[1]);
    }
    if (w == 0) {
        /* aligned (the L2 line) or diagonal: one line, normal towards b */
        ch->np = 1;
        ch->nx[0] = fx, ch->ny[0] = fy, ch->c[0] = fx * mx + fy * my;
        ch->sc[0] = sx != 0 && sy != 0 ? SQRT2 : 1.0;
        return;
    }
    double dx = fabs(bx - ax), dy = fabs(by - ay);
    ch->np = 3;
    /* the middle piece and its two ends, counter-clockwise order first;
     * bend 0 is reflex iff the chain turns right there (heading (-ny, nx)) */
    if (w > 0) {
        double s = 0.5 * (dx - dy);
        ch->nx[1] = fx, ch->ny[1] = 0, ch->c[1] = fx * mx + 0.0 * my;
        ch->bx[0] = ch->bx[1] = mx;
        ch->by[0] = sx > 0 ? my - s : my + s, ch->by[1] = sx > 0 ? my + s : my - s;
        ch->reflex = sx * sy > 0 ? 0 : 1;
    } else {
        double s = 0.5 * (dy - dx);
        ch->nx[1] = 0, ch->ny[1] = fy, ch->c[1] = 0.0 * mx + fy * my;
        ch->by[0] = ch->by[1] = my;
        ch->bx[0] = sy < 0 ? mx - s : mx + s, ch->bx[1] = sy < 0 ? mx + s : mx - s;
        ch->reflex = sx * sy < 0 ? 0 : 1;
    }
    ch->nx[0] = ch->nx[2] = fx, ch->ny[0] = ch->ny[2] = fy;
    ch->c[0] = fx * ch->bx[0] + fy * ch->by[0];
    ch->c[2] = fx * ch->bx[1] + fy * ch->by[1];
    ch->sc[0] = ch->sc[2] = SQRT2, ch->sc[1] = 1.0;
}

static void make_chain(const double *a, const double *b, double ox, double oy, chain *ch)
{
    chain_body(a, b, ox, oy, 0, ch);
}

/* make_chain(g, b, g[0], g[1], ch) for the dual path, inlined. */
static inline void chain_at(const double *g, const double *b, chain *ch)
{
    chain_body(g, b, g[0], g[1], 1, ch);
}

/* Tolerance of a piece's line: tol times |n|. */
static inline double piece_tol(const chain *ch, int p, double tol)
{
    return ch->sc[p] * tol;
}

/* Polygon buffers: (x, y, n) with capacity cap.  Callers make room first
 * (room_for_cut), so overflow is a bug, reported by the cell's assertion. */
typedef struct poly {
    double *x, *y;
    unsigned char *mk; /* cap + 4 bytes: the vertices' classes in a clip
                        * (scratch, shared by the two buffers) */
    size_t n, cap;
    int overflow;
} poly;

static inline void poly_reset(poly *o) { o->n = 0; }

/* Appends (x, y) unless it lies within tol (both coordinates) of the last
 * vertex kept: the merge of near vertices, made as they come. */
static inline void emit_if(poly *o, double x, double y, double tol, int want)
{
    size_t n = o->n;
    /* no branch on the merge (with axis-parallel edges everywhere it is a
     * coin toss for the predictor): the vertex is written in any case and
     * counted when kept; slot 0 stands in for the last one when there is
     * none (and is not compared then) */
    size_t l = n ? n - 1 : 0;
    int keep = want & !((n != 0) & (fabs(x - o->x[l]) <= tol) & (fabs(y - o->y[l]) <= tol));
    if (n >= o->cap) {
        o->overflow |= keep;
        return;
    }
    o->x[n] = x, o->y[n] = y, o->n = n + (size_t)keep;
}

/* emit_if, when wanted: appends (x, y) when want is 1. */
static inline void emit(poly *o, double x, double y, double tol) { emit_if(o, x, y, tol, 1); }

/* Appends a vertex that follows the last one kept in the input polygon:
 * consecutive vertices of a finished polygon are more than tol apart in
 * some coordinate, so the merge test can be skipped. */
static inline void emit_next(poly *o, double x, double y)
{
    size_t n = o->n;
    if (n >= o->cap) {
        o->overflow = 1;
        return;
    }
    o->x[n] = x, o->y[n] = y, o->n = n + 1;
}

/* Appends in's vertices X, Y [i, j), each following the one before it in
 * a finished polygon: once one is kept (or *plain says the last vertex kept
 * is the one before i), the rest need no merge test and go in as a block.
 * *plain ends set when the last one went in. */
static inline void emit_run(poly *o, const double *X, const double *Y, size_t i, size_t j,
                            int *plain, double tol)
{
    for (; i < j && !*plain; i++) {
        size_t m0 = o->n;
        emit(o, X[i], Y[i], tol);
        *plain = o->n > m0;
    }
    if (i == j) return;
    size_t k = j - i;
    if (o->n + k > o->cap) {
        o->overflow = 1;
        return;
    }
    memcpy(o->x + o->n, X + i, k * sizeof *X);
    memcpy(o->y + o->n, Y + i, k * sizeof *Y);
    o->n += k;
}

/* Merges the last vertices with the first; fewer than 3 left means empty. */
static inline void finish(poly *o, double tol)
{
    size_t k = o->n;
    while (k > 1 && fabs(o->x[k - 1] - o->x[0]) <= tol && fabs(o->y[k - 1] - o->y[0]) <= tol)
        k--;
    o->n = k >= 3 ? k : 0;
}

/* Largest L-infinity distance from the origin to a vertex. */
static inline double reach(const poly *p)
{
    double r = 0.0;
    for (size_t q = 0; q < p->n; q++) {
        double x = fabs(p->x[q]), y = fabs(p->y[q]);
        double d = x > y ? x : y;
        r = d > r ? d : r;
    }
    return r;
}

static inline int classify(double s, double tl) { return s > tl ? 1 : s < -tl ? -1 : 0; }

/* in (star-shaped about the origin, which lies in nx.v <= c) cut by that
 * half-plane, into out; tl is the line's tolerance.  Sutherland-Hodgman is
 * exact for this case: the boundary leaves and re-enters the half-plane in
 * angular order. */
static void clip_half(const poly *in, double nx, double ny, double c, double tl, double tol,
                      poly *o)
{
    poly_reset(o);
    size_t n = in->n;
    if (n == 0) return;
    const double *X = in->x, *Y = in->y;
    double sp = nx * X[n - 1] + ny * Y[n - 1] - c;
    int cp = classify(sp, tl);
    /* kept: the last vertex emitted is X[j] itself (then X[i], its
     * successor in a finished polygon, needs no merge test) */
    int kept = 0;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
        double si = nx * X[i] + ny * Y[i] - c;
        int ci = classify(si, tl);
        if (ci * cp < 0) {
            double t = sp / (sp - si);
            emit(o, X[j] + t * (X[i] - X[j]), Y[j] + t * (Y[i] - Y[j]), tol);
            kept = 0;
        }
        if (ci <= 0) {
            size_t m = o->n;
            if (kept) emit_next(o, X[i], Y[i]);
            else emit(o, X[i], Y[i], tol);
            kept = o->n > m;
        } else {
            kept = 0;
        }
        sp = si, cp = ci;
    }
    finish(o, tol);
}

static inline double snap(double s, double tl) { return fabs(s) > tl ? s : 0.0; }

/* Parameter of the crossing of line s = 0 on the edge from s = sa to s = sb
 * (clamped to [0, 1]). */
static inline double cross_t(double sa, double sb)
{
    if (sa == sb) return 0.0;
    double t = sa / (sa - sb);
    return t < 0 ? 0 : t > 1 ? 1 : t;
}

/* in minus the convex wedge W = {nb.v > cb} n {nc.v > cc} with apex
 * (px, py), into out (tb, tc: the lines' tolerances); in is star-shaped
 * about the origin and lies where the rest of W is beyond every ray from
 * the origin (see the opening comment), so the boundary enters W once and
 * leaves it once per excursion; the cut follows W's boundary, turning at
 * the apex when it leaves across the other line. */
static void clip_wedge(const poly *in, double nbx, double nby, double cb, double tb, double ncx,
                       double ncy, double cc, double tc, double px, double py, double tol,
                       poly *o)
{
    poly_reset(o);
    size_t n = in->n;
    if (n == 0) return;
    size_t s0 = n;
    for (size_t i = 0; i < n && s0 == n; i++) {
        double sb = nbx * in->x[i] + nby * in->y[i] - cb;
        double sc = ncx * in->x[i] + ncy * in->y[i] - cc;
        if (!(sb > tb && sc > tc)) s0 = i;
    }
    if (s0 == n) return;
    int eline = 0;
    double ax = in->x[s0], ay = in->y[s0];
    /* values within tolerance of a line are snapped onto it, so that every
     * edge sees the vertex's one classification */
    double sbA = snap(nbx * ax + nby * ay - cb, tb), scA = snap(ncx * ax + ncy * ay - cc, tc);
    int wA = 0;
    size_t ib = s0;
    for (size_t e = 0; e < n; e++) {
        ib = ib + 1 == n ? 0 : ib + 1;
        double bx = in->x[ib], by = in->y[ib];
        double sbB = snap(nbx * bx + nby * by - cb, tb), scB = snap(ncx * bx + ncy * by - cc, tc);
        int wB = sbB > 0 && scB > 0;
        double ex = bx - ax, ey = by - ay;
        if (!wA) emit(o, ax, ay, tol);
        if (!wA && !wB) {
            /* the edge may cross W near its apex: only if it gets beyond
             * both lines */
            if ((sbA > 0 || sbB > 0) && (scA > 0 || scB > 0)) {
                double b0 = sbA > 0 ? 0 : cross_t(sbA, sbB);
                double b1 = sbA > 0 ? (sbB > 0 ? 1 : cross_t(sbA, sbB)) : 1;
                double c0 = scA > 0 ? 0 : cross_t(scA, scB);
                double c1 = scA > 0 ? (scB > 0 ? 1 : cross_t(scA, scB)) : 1;
                double lo = b0 > c0 ? b0 : c0, hi = b1 < c1 ? b1 : c1;
                if (lo < hi) {
                    double el = sqrt(ex * ex + ey * ey);
                    if ((hi - lo) * el > tol && (ex * (py - ay) - ey * (px - ax)) > tol * el) {
                        emit(o, ax + lo * ex, ay + lo * ey, tol);
                        emit(o, px, py, tol);
                        emit(o, ax + hi * ex, ay + hi * ey, tol);
                    }
                }
            }
        } else if (!wA && wB) {
            double tB = sbA >= 0 ? 0 : cross_t(sbA, sbB);
            double tC = scA >= 0 ? 0 : cross_t(scA, scB);
            /* A beyond one line already enters across the other */
            eline = sbA > 0 ? 1 : scA > 0 ? 0 : tB >= tC ? 0 : 1;
            double t = eline == 0 ? tB : tC;
            emit(o, ax + t * ex, ay + t * ey, tol);
        } else if (wA && !wB) {
            double tB = sbB >= 0 ? 1 : cross_t(sbA, sbB);
            double tC = scB >= 0 ? 1 : cross_t(scA, scB);
            int xline = sbB > 0 ? 1 : scB > 0 ? 0 : tB <= tC ? 0 : 1;
            double t = xline == 0 ? tB : tC;
            if (xline != eline) emit(o, px, py, tol);
            emit(o, ax + t * ex, ay + t * ey, tol);
        }
        ax = bx, ay = by, sbA = sbB, scA = scB, wA = wB;
    }
    finish(o, tol);
}

/* Is the apex (px, py) inside the polygon?  A crossing-number test. */
static int apex_inside(const poly *p, double px, double py)
{
    int in = 0;
    for (size_t i = 0, j = p->n - 1; i < p->n; j = i++) {
        double x = p->x[i], y = p->y[i];
        if ((y > py) != (p->y[j] > py)) {
            double xc = p->x[j] + (py - p->y[j]) * (x - p->x[j]) / (y - p->y[j]);
            if (px < xc) in = !in;
        }
    }
    return in;
}

/* Does a vertex lie in the open wedge {nb.v > cb + tb} n {nc.v > cc + tc}? */
static int vertex_in_wedge(const poly *p, double nbx, double nby, double cb, double tb,
                           double ncx, double ncy, double cc, double tc)
{
    for (size_t q = 0; q < p->n; q++) {
        double x = p->x[q], y = p->y[q];
        if (nbx * x + nby * y - cb > tb && ncx * x + ncy * y - cc > tc) return 1;
    }
    return 0;
}

/* The octagon hull of a polygon: its largest x, -x, y, -y, x + y, x - y,
 * -x + y and -x - y over the vertices.  L-inf cells have their edges in
 * these eight directions (but for the domain's), so it hugs them. */
typedef struct octagon {
    double s[8];
} octagon;

static void octagon_of(const poly *p, octagon *o)
{
    /* four ranges, x, y, x + y and x - y; the other four sides are their
     * negated minima (negation is exact) */
    double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY;
    double ul = INFINITY, uh = -INFINITY, vl = INFINITY, vh = -INFINITY;
    const double *X = p->x, *Y = p->y;
    for (size_t q = 0; q < p->n; q++) {
        double x = X[q], y = Y[q], u = x + y, v = x - y;
        xl = x < xl ? x : xl, xh = x > xh ? x : xh;
        yl = y < yl ? y : yl, yh = y > yh ? y : yh;
        ul = u < ul ? u : ul, uh = u > uh ? u : uh;
        vl = v < vl ? v : vl, vh = v > vh ? v : vh;
    }
    o->s[0] = xh, o->s[1] = -xl, o->s[2] = yh, o->s[3] = -yl;
    o->s[4] = uh, o->s[5] = vh, o->s[6] = -vl, o->s[7] = -ul;
}

/* The octagon's support in the direction of a piece's normal. */
static inline double support(const octagon *o, double nx, double ny)
{
    if (ny == 0) return nx > 0 ? o->s[0] : o->s[1];
    if (nx == 0) return ny > 0 ? o->s[2] : o->s[3];
    if (nx > 0) return ny > 0 ? o->s[4] : o->s[5];
    return ny > 0 ? o->s[6] : o->s[7];
}

/* 1 when the chain's owner certainly takes nothing from a polygon inside
 * the octagon: the octagon lies in H_h n H_p or in H_h n H_q (both inside
 * D), each half-plane up to the tolerance the clipping itself uses, so the
 * answer agrees with the vertex test of clip_dominance. */
static int octagon_inside(const octagon *o, const chain *ch, double tol)
{
    if (ch->np == 1) return support(o, ch->nx[0], ch->ny[0]) - ch->c[0] <= piece_tol(ch, 0, tol);
    int r = ch->reflex, h = r == 0 ? 2 : 0, p = r, q = r + 1;
    if (support(o, ch->nx[h], ch->ny[h]) - ch->c[h] > piece_tol(ch, h, tol)) return 0;
    return support(o, ch->nx[p], ch->ny[p]) - ch->c[p] <= piece_tol(ch, p, tol) ||
           support(o, ch->nx[q], ch->ny[q]) - ch->c[q] <= piece_tol(ch, q, tol);
}

/* The box of the generators that can take a part of a polygon inside the
 * octagon, relative to its owner: j takes y only if |y - x_j| <= |y|, so
 * x_j lies within |y| of y in each coordinate, and y_x + |y| = max(2 y_x,
 * y_x + y_y, y_x - y_y, 0) (likewise for the other three sides).  margin
 * covers the clipping tolerance. */
static void danger_box(const octagon *o, double margin, double box[4])
{
    const double *s = o->s;
#define MAX2(a, b) ((a) > (b) ? (a) : (b))
#define MAX4(a, b, c, d) MAX2(MAX2(a, b), MAX2(c, d))
    box[0] = -MAX4(2 * s[1], s[6], s[7], 0.0) - margin;
    box[1] = MAX4(2 * s[0], s[4], s[5], 0.0) + margin;
    box[2] = -MAX4(2 * s[3], s[5], s[7], 0.0) - margin;
    box[3] = MAX4(2 * s[2], s[4], s[6], 0.0) + margin;
#undef MAX4
#undef MAX2
}

static inline void swap_poly(poly *a, poly *b)
{
    poly s = *a;
    *a = *b;
    *b = s;
}

/* The part of [0, 1] where the value going linearly from sa to sb (both
 * snapped) is positive: [*lo, *hi], empty when *lo > *hi. */
static inline void above(double sa, double sb, double *lo, double *hi)
{
    if (sa > 0) *lo = 0, *hi = sb > 0 ? 1 : cross_t(sa, sb);
    else if (sb > 0) *lo = cross_t(sa, sb), *hi = 1;
    else *lo = 1, *hi = 0;
}

/* One excursion of an edge outside D: parameters and the pieces of the
 * chain it leaves and re-enters D across. */
typedef struct span {
    double lo, hi;
    int plo, phi;
} span;

/* The three lines of a three-piece chain as clip_chain reads them: h the
 * plain half-plane, p and q the pieces at the reflex bend (apex), each with
 * its tolerance.  A vertex's class: bit 1 beyond h, 2 beyond p, 4 beyond q
 * (past the tolerance, which is where its snapped value is positive). */
typedef struct lines {
    double hx, hy, hc, th, px, py, pc, tp, qx, qy, qc, tq, apx, apy;
    int h, p, q;
} lines;

static inline void lines_of(const chain *ch, double tol, lines *L)
{
    int r = ch->reflex;
    L->h = r == 0 ? 2 : 0, L->p = r, L->q = r + 1;
    L->hx = ch->nx[L->h], L->hy = ch->ny[L->h], L->hc = ch->c[L->h], L->th = piece_tol(ch, L->h, tol);
    L->px = ch->nx[L->p], L->py = ch->ny[L->p], L->pc = ch->c[L->p], L->tp = piece_tol(ch, L->p, tol);
    L->qx = ch->nx[L->q], L->qy = ch->ny[L->q], L->qc = ch->c[L->q], L->tq = piece_tol(ch, L->q, tol);
    L->apx = ch->bx[r], L->apy = ch->by[r];
}

/* The classes of a vertex outside D (beyond h, or beyond both p and q)
 * as a bit set over the 8 classes; the same set tells whether an
 * edge whose ends have classes ma, mb may leave D (ma | mb in it: an end
 * beyond h, or the edge getting beyond both wedge lines).  Every other
 * edge is copied as it is (its first vertex). */
#define OUTSIDE_SET 0xEAu
static inline unsigned outside_bits(unsigned m) { return (OUTSIDE_SET >> m) & 1; }
static inline unsigned edge_may_cut(unsigned ma, unsigned mb) { return outside_bits(ma | mb); }

/* The classes of the n vertices of in, into in->mk[0..n), four vertices
 * at a time in GCC's generic vectors (lowered to whatever the target has;
 * each lane is the scalar IEEE expression, so the classes do not depend on
 * it).  The last block reads up to 3 slots past n: room_for_cut keeps the
 * buffers far larger, and those lanes' bytes are never read. */
typedef double v4d __attribute__((vector_size(32)));
typedef long long v4l __attribute__((vector_size(32)));

static inline v4d load4(const double *p)
{
    v4d v;
    memcpy(&v, p, sizeof v);
    return v;
}

static void classify_chain(const poly *in, const lines *L)
{
    const double hx = L->hx, hy = L->hy, hc = L->hc, th = L->th;
    const double px = L->px, py = L->py, pc = L->pc, tp = L->tp;
    const double qx = L->qx, qy = L->qy, qc = L->qc, tq = L->tq;
    const double *X = in->x, *Y = in->y;
    unsigned char *mk = in->mk;
    for (size_t i = 0; i < in->n; i += 4) {
        v4d x = load4(X + i), y = load4(Y + i);
        v4l m = ((hx * x + hy * y - hc > th) & 1) | ((px * x + py * y - pc > tp) & 2) |
                ((qx * x + qy * y - qc > tq) & 4);
        for (int k = 0; k < 4; k++) mk[i + k] = (unsigned char)m[k];
    }
}

/* What the classes of a polygon's vertices show. */
enum { SEEN_BEYOND = 1, SEEN_WEDGE = 2, SEEN_EDGE = 4 };

/* The SEEN_ flags of the classified polygon in. */
static unsigned scan_classes(const poly *in)
{
    size_t n = in->n;
    const unsigned char *mk = in->mk;
    unsigned f = 0, mp = n ? mk[n - 1] : 0;
    for (size_t i = 0; i < n; i++) {
        unsigned m = mk[i];
        f |= (m & 1) | ((unsigned)((m & 6) == 6) << 1) | edge_may_cut(mp, m) << 2;
        mp = m;
    }
    return f;
}

/* The first vertex in D of the classified polygon in (n when none is). */
static inline size_t first_inside(const poly *in)
{
    size_t i = 0;
    while (i < in->n && outside_bits(in->mk[i])) i++;
    return i;
}

/* in cut by D = H_h n (H_p u H_q) (a three-piece chain, see the opening
 * comment) in one pass, into out, starting at s0, a vertex in D (see
 * first_inside).  The boundary of D is the chain, its pieces in counter-
 * clockwise order about the origin, and in (star-shaped about the origin,
 * counter-clockwise) leaves and re-enters D in that angular order, so
 * between leaving across piece i and re-entering across piece j it follows
 * the chain through bends i..j-1.  Each vertex is classified once per line
 * (snapped values) and every edge reads those; the outside part of an edge
 * is the union of where it is beyond h and where it is in the wedge beyond
 * p and q, with the same tie rules and the same guard for an edge cutting
 * past the reflex bend as clip_wedge.  Most edges cannot leave D
 * (edge_may_cut): their first vertex is copied and nothing else is done. */
static void clip_chain(const poly *in, const chain *ch, const lines *L, size_t s0, double tol,
                       poly *o)
{
    poly_reset(o);
    size_t n = in->n;
    const double *X = in->x, *Y = in->y;
    const int h = L->h, p = L->p, q = L->q;
    const double hx = L->hx, hy = L->hy, hc = L->hc, th = L->th;
    const double px = L->px, py = L->py, pc = L->pc, tp = L->tp;
    const double qx = L->qx, qy = L->qy, qc = L->qc, tq = L->tq;
    const double apx = L->apx, apy = L->apy;
    const unsigned char *mk = in->mk;
    /* plain: the last vertex emitted is the one before A in the input, so
     * A needs no merge test (consecutive vertices of a finished polygon are
     * more than tol apart) */
    int xp = 0, plain = 0;
    size_t ia = s0;
    for (size_t e = 0; e < n;) {
        size_t ib = ia + 1 == n ? 0 : ia + 1;
        unsigned mA = mk[ia], mB = mk[ib];
        if (!edge_may_cut(mA, mB)) {
            /* a run of edges that cannot leave D: their first vertices
             * (all in D) are copied */
            size_t k = 1, jb = ib;
            while (e + k < n) {
                size_t jn = jb + 1 == n ? 0 : jb + 1;
                if (edge_may_cut(mk[jb], mk[jn])) break;
                jb = jn, k++;
            }
            if (ia + k <= n) {
                emit_run(o, X, Y, ia, ia + k, &plain, tol);
            } else {
                emit_run(o, X, Y, ia, n, &plain, tol);
                emit_run(o, X, Y, 0, ia + k - n, &plain, tol);
            }
            e += k, ia = jb;
            continue;
        }
        double ax = X[ia], ay = Y[ia], bx = X[ib], by = Y[ib];
        unsigned oA = outside_bits(mA), oB = outside_bits(mB);
        e++, ia = ib;
        if (!oA) {
            size_t m0 = o->n;
            if (plain) emit_next(o, ax, ay);
            else emit(o, ax, ay, tol);
            plain = o->n > m0;
        }
        /* an edge with neither end outside D and no end beyond h can only
         * cut past the reflex bend, which needs the bend on its left */
        if (((mA | mB) & 1) || oA || oB || (bx - ax) * (apy - ay) - (by - ay) * (apx - ax) > 0) {
            plain = 0;
            if (((mA | mB) & 6) != 6) {
                /* only h can cut here: a plain half-plane crossing (what
                 * the general case below does with one span) */
                double shA = snap(hx * ax + hy * ay - hc, th), shB = snap(hx * bx + hy * by - hc, th);
                double t = cross_t(shA, shB);
                if (!oA) {
                    emit(o, ax + t * (bx - ax), ay + t * (by - ay), tol);
                    xp = h;
                } else if (!oB) {
                    for (int m = xp; m < h; m++) emit(o, ch->bx[m], ch->by[m], tol);
                    emit(o, ax + t * (bx - ax), ay + t * (by - ay), tol);
                }
                continue;
            }
            double shA = snap(hx * ax + hy * ay - hc, th), spA = snap(px * ax + py * ay - pc, tp),
                   sqA = snap(qx * ax + qy * ay - qc, tq);
            double shB = snap(hx * bx + hy * by - hc, th), spB = snap(px * bx + py * by - pc, tp),
                   sqB = snap(qx * bx + qy * by - qc, tq);
            int wA = spA > 0 && sqA > 0, wB = spB > 0 && sqB > 0;
            double ex = bx - ax, ey = by - ay;
            span sp[2];
            int ns = 0;
            double l0, l1;
            above(shA, shB, &l0, &l1);
            if (shA > 0 || shB > 0) sp[ns++] = (span){l0, l1, h, h};
            if ((spA > 0 || spB > 0) && (sqA > 0 || sqB > 0)) {
                double b0, b1, c0, c1;
                above(spA, spB, &b0, &b1);
                above(sqA, sqB, &c0, &c1);
                span w;
                w.lo = b0 > c0 ? b0 : c0, w.hi = b1 < c1 ? b1 : c1;
                /* A beyond one line already enters across the other */
                w.plo = spA > 0 ? q : sqA > 0 ? p : b0 >= c0 ? p : q;
                w.phi = spB > 0 ? q : sqB > 0 ? p : b1 <= c1 ? p : q;
                int keep = wA || wB;
                if (!keep && w.lo < w.hi) {
                    /* the edge may cut past the reflex bend: only if it
                     * gets beyond both lines, left of the bend */
                    double el = sqrt(ex * ex + ey * ey);
                    keep = (w.hi - w.lo) * el > tol && (ex * (apy - ay) - ey * (apx - ax)) > tol * el;
                }
                if (keep) {
                    if (ns && w.lo < sp[0].lo) sp[1] = sp[0], sp[0] = w;
                    else sp[ns] = w;
                    ns++;
                }
            }
            if (ns == 2 && sp[0].hi >= sp[1].lo) {
                if (sp[1].hi > sp[0].hi) sp[0].hi = sp[1].hi, sp[0].phi = sp[1].phi;
                ns = 1;
            }
            for (int k = 0; k < ns; k++) {
                if (!(k == 0 && oA)) {
                    emit(o, ax + sp[k].lo * ex, ay + sp[k].lo * ey, tol);
                    xp = sp[k].plo;
                }
                if (k == ns - 1 && oB) break;
                for (int m = xp; m < sp[k].phi; m++) emit(o, ch->bx[m], ch->by[m], tol);
                emit(o, ax + sp[k].hi * ex, ay + sp[k].hi * ey, tol);
            }
        }
    }
    finish(o, tol);
}

/* *a cut by the dominance region of the chain's owner, ping-ponging
 * through b; the result ends in *a; returns 1 when it may have changed.
 * The vertices are classified once (classify_chain): when no edge can leave D
 * the polygon stays as it is; with sure = 0 (the certificate's candidates,
 * which mostly take nothing) it also stays when no vertex is beyond the
 * plain half-plane, none in the wedge, and the wedge's apex is not inside
 * the polygon, the one way the wedge can take a part without holding a
 * vertex.  A three-piece chain then cuts in one pass (clip_chain); the
 * two-step path (half-plane, then wedge) is kept for a polygon with no
 * vertex in D. */
static int clip_dominance(poly *a, poly *b, const chain *ch, double tol, int sure)
{
    if (ch->np == 1) {
        double nx = ch->nx[0], ny = ch->ny[0], c = ch->c[0], tl = piece_tol(ch, 0, tol);
        size_t q = 0;
        while (q < a->n && nx * a->x[q] + ny * a->y[q] - c <= tl) q++;
        if (q == a->n) return 0;
        clip_half(a, nx, ny, c, tl, tol, b);
        swap_poly(a, b);
        a->overflow |= b->overflow;
        return 1;
    }
    lines L;
    lines_of(ch, tol, &L);
    classify_chain(a, &L);
    size_t s0 = first_inside(a);
    int beyond = 0, wedge = 0;
    if (!sure) {
        /* the 1-ring nearly always cuts: its scan is left out */
        unsigned f = scan_classes(a);
        if (!(f & SEEN_EDGE)) return 0;
        beyond = (f & SEEN_BEYOND) != 0, wedge = (f & SEEN_WEDGE) != 0;
        if (!beyond && !wedge && !apex_inside(a, L.apx, L.apy)) return 0;
    }
    if (s0 < a->n) {
        clip_chain(a, ch, &L, s0, tol, b);
        swap_poly(a, b);
        a->overflow |= b->overflow;
        return 1;
    }
    /* no vertex in D: the two-step path */
    if (sure) {
        unsigned f = scan_classes(a);
        beyond = (f & SEEN_BEYOND) != 0, wedge = (f & SEEN_WEDGE) != 0;
    }
    if (beyond) {
        clip_half(a, L.hx, L.hy, L.hc, L.th, tol, b);
        swap_poly(a, b);
        a->overflow |= b->overflow;
        if (a->overflow || a->n == 0) return 1;
        wedge = vertex_in_wedge(a, L.px, L.py, L.pc, L.tp, L.qx, L.qy, L.qc, L.tq);
    }
    if (!wedge && !apex_inside(a, L.apx, L.apy)) return beyond;
    clip_wedge(a, L.px, L.py, L.pc, L.tp, L.qx, L.qy, L.qc, L.tq, L.apx, L.apy, tol, b);
    swap_poly(a, b);
    a->overflow |= b->overflow;
    return 1;
}

int cvt_cells_linf_dominates(const double *a, const double *b, const double *y);
int cvt_cells_linf_bisector(const double *a, const double *b, double *px, double *py,
                            double *dir);

/* For tests: 1 when y lies in the dominance region of a against b (with the
 * tie rule), from the same half-plane description the clipping uses. */
int cvt_cells_linf_dominates(const double *a, const double *b, const double *y)
{
    chain ch;
    make_chain(a, b, 0.0, 0.0, &ch);
    int in[3];
    for (int p = 0; p < ch.np; p++) in[p] = ch.nx[p] * y[0] + ch.ny[p] * y[1] <= ch.c[p];
    if (ch.np == 1) return in[0];
    return ch.reflex == 0 ? ((in[0] || in[1]) && in[2]) : (in[0] && (in[1] || in[2]));
}

/* For tests: the bends of the bisector (0 or 2, counter-clockwise about a)
 * into px, py, and the unit direction of the line or of the two rays
 * (pointing along the counter-clockwise order) into dir[0..1]. */
int cvt_cells_linf_bisector(const double *a, const double *b, double *px, double *py,
                            double *dir)
{
    chain ch;
    make_chain(a, b, 0.0, 0.0, &ch);
    double hx = -ch.ny[0], hy = ch.nx[0], l = sqrt(hx * hx + hy * hy);
    dir[0] = hx / l, dir[1] = hy / l;
    if (ch.np == 1) {
        /* a point of the line: the midpoint */
        px[0] = 0.5 * a[0] + 0.5 * b[0], py[0] = 0.5 * a[1] + 0.5 * b[1];
        return 0;
    }
    for (int k = 0; k < 2; k++) px[k] = ch.bx[k], py[k] = ch.by[k];
    return 2;
}

static inline double linf(double dx, double dy)
{
    dx = fabs(dx), dy = fabs(dy);
    return dx > dy ? dx : dy;
}

/* The two polygon buffers in the scratch arrays, and the class bytes of a
 * clip's input in c->cc_in (the L2 cells' flags, unused here). */
static inline cvt_status halves(cvt_cells *c, poly *a, poly *b)
{
    size_t half = c->cap_s / 2;
    if (half + 8 > c->cap_in) CVT_TRY(cvt_grow(c->alloc, (void **)&c->cc_in, &c->cap_in, half + 8, 1));
    a->x = c->sx, a->y = c->sy, a->cap = half, a->overflow = 0;
    b->x = c->sx + half, b->y = c->sy + half, b->cap = half, b->overflow = 0;
    a->mk = b->mk = c->cc_in;
    poly_reset(a);
    poly_reset(b);
    return CVT_OK;
}

/* Makes room for one more cut of *a: a half-plane clip emits at most 2
 * vertices an edge, a wedge clip 3, a one-pass clip by a chain 5.  Growing moves *a to the front. */
static cvt_status room_for_cut(cvt_cells *c, poly *a, poly *b)
{
    size_t need = 5 * a->n + 8;
    if (need <= a->cap) return CVT_OK;
    size_t off = (size_t)(a->x - c->sx), n = a->n;
    CVT_TRY(cvt_cells_reserve_scratch(c, need));
    memmove(c->sx, c->sx + off, n * sizeof(double));
    memmove(c->sy, c->sy + off, n * sizeof(double));
    CVT_TRY(halves(c, a, b));
    a->n = n;
    return CVT_OK;
}

/* A bucket grid over the domain's box, ~1 generator a bucket (duplicates
 * left out): bucket b holds slots [start[b], start[b + 1]), slot q the
 * generator id[q] at (xy[2q], xy[2q + 1]).  Bucket numbers come from one
 * monotone formula, so a coordinate range maps onto a bucket range. */
typedef struct grid {
    size_t nx, ny;
    double x0, y0, ix, iy;
    const cvt_idx *start, *id;
    const double *xy;
    /* NULL, or (grid_boxes) the box of each bucket's points, bb[4k ..
     * 4k + 3] = x min, x max, y min, y max (an empty one +inf, -inf, +inf,
     * -inf), and of each column's, cb[2x], cb[2x + 1] = x min, x max */
    const double *bb, *cb;
} grid;

static inline size_t bucket_x(const grid *gr, double x)
{
    double f = (x - gr->x0) * gr->ix;
    return f <= 0 ? 0 : f >= (double)(gr->nx - 1) ? gr->nx - 1 : (size_t)f;
}

static inline size_t bucket_y(const grid *gr, double y)
{
    double f = (y - gr->y0) * gr->iy;
    return f <= 0 ? 0 : f >= (double)(gr->ny - 1) ? gr->ny - 1 : (size_t)f;
}

/* The dual path takes fans of at most DUAL_MAX triangles (see dual_cell);
 * its polygon has at most 3 vertices a ring vertex, and one square a fan
 * triangle (inside_all), padded to a multiple of 4. */
enum { DUAL_MAX = 24, EB_MAX = DUAL_MAX + 4 };

/* Per-build state of the cell construction. */
typedef struct builder {
    const cvt_dt *dt;
    const cvt_domain *dom;
    cvt_cells *c;
    double tol;
    grid gr;
    uint32_t *vmark; /* n_points + 1: the cell that last met the vertex */
    uint32_t *tmark; /* n_tri: the cell whose flood last queued the triangle */
    int marks_ready; /* the marks are cleared (see flood) */
    int box;         /* the domain is its bounding box */
    /* the squares of the dual polygon's centres, the current cell's (neb =
     * 0: none; see inside_all), padded to a multiple of 4 with empty boxes */
    size_t neb;
    double ebx0[EB_MAX], ebx1[EB_MAX], eby0[EB_MAX], eby1[EB_MAX];
    int oct_ok; /* the certificate's octagon is that of the polygon */
    /* per triangle, made for all before the cells (see tri_square):
     * tstate TRI_BAD, or TRI_GOOD with the centre of its
     * circumsquare relative to its vertex 0 in tc[2t], tc[2t + 1]; or
     * TRI_NEAR, a TRI_GOOD but for other generators in the square */
    unsigned char *tstate;
    double *tc;
    /* tri_square's constants: the largest square radius it takes (4 times
     * the domain's side), and bucket_x, bucket_y's numbers for the four
     * sides of a box at once (x0, x0, y0, y0; ix, ix, iy, iy; the last
     * bucket's numbers) */
    double rmax;
    v4d gorg, gin, gtop;
    /* the certificate's tables (see certify), of the failing edges' boxes:
     * on coarse cells (cnx x cny, 2^CERT_SHIFT buckets a side) fdiff, a
     * difference table of (cnx + 1) x (cny + 1) words, and fsum, the
     * cells within one of a covered one; on buckets gdiff, the same, and
     * gsum, the prefix sums of the covered buckets, (nx + 1) x (ny + 1)
     * words each; nfail: the marks */
    int32_t *fdiff, *gdiff;
    uint32_t *fsum, *gsum;
    size_t cnx, cny, nfail;
    uint32_t *ckey;  /* n_tri: a certified triangle's vertex 0's coarse cell */
    uint32_t *vcell; /* n_points: each generator's coarse cell */
    double cside; /* a coarse cell's shorter side, less a little */
    unsigned char *cert_out; /* NULL, or the test hook's (cvt_cells_linf_certified) */
} __attribute__((aligned(64))) builder; /* a cache line of its own: one a thread */

/* one bit each, so that a fan's states are read as their union */
enum { TRI_BAD = 1, TRI_GOOD = 2, TRI_NEAR = 4, TRI_CERT = 8 /* inside certify only */ };

/* The certificate's coarse cells: 2^CERT_SHIFT buckets a side. */
enum { CERT_SHIFT = 3 };


/* Grid bucket counts above this send the certificate to the flood, when
 * they are also above GRID_CROWDED points a bucket the box spans (a
 * cluster); else its buckets are scanned one point after the other. */
enum { GRID_MAX_SCAN = 96, GRID_CROWDED = 8 };

/* Lays the grid and the marks out in c->cc: 2n doubles of coordinates,
 * then 32-bit words: bucket starts, ids, cell sizes (*count), vertex and
 * triangle marks.  The grid is filled here when fill is set (else by
 * grid_threaded, the same numbers). */
static cvt_status build_grid(builder *B, uint32_t **count, int fill)
{
    const cvt_dt *dt = B->dt;
    const cvt_domain *dom = B->dom;
    cvt_cells *c = B->c;
    grid *gr = &B->gr;
    size_t n = dt->n_points, nt = dt->n_tri;
    double w = dom->xmax - dom->xmin, h = dom->ymax - dom->ymin;
    /* one generator a bucket: tri_square's squares, the most scanned,
     * span two or three buckets a side, and coarser buckets mostly add
     * points outside them */
    double nb = (double)n + 1.0;
    double fx = sqrt(nb * w / h);
    gr->nx = fx < 1 ? 1 : fx > 1e6 ? 1000000 : (size_t)fx;
    double fy = nb / (double)gr->nx;
    gr->ny = fy < 1 ? 1 : fy > 1e6 ? 1000000 : (size_t)fy;
    size_t nbk = gr->nx * gr->ny;
    gr->x0 = dom->xmin, gr->y0 = dom->ymin;
    gr->ix = (double)gr->nx / w, gr->iy = (double)gr->ny / h;
    B->cnx = ((gr->nx - 1) >> CERT_SHIFT) + 1, B->cny = ((gr->ny - 1) >> CERT_SHIFT) + 1;
    /* a coarse cell's shorter side, a little less for the roundings of the
     * formula */
    double cw = (double)(1 << CERT_SHIFT) * w / (double)gr->nx;
    double chh = (double)(1 << CERT_SHIFT) * h / (double)gr->ny;
    B->cside = (cw < chh ? cw : chh) * (1 - 0x1p-20);
    size_t nbt = (B->cnx + 1) * (B->cny + 1), nbf = (gr->nx + 1) * (gr->ny + 1);
    size_t words = (nbk + 1) + n + n + (n + 1) + nt + 2 * nbt + 2 * nbf + nt + n;
    size_t need = 2 * n + (words + 1) / 2 + 2 * nt + (nt + 7) / 8;
    if (need > c->cap_cc) CVT_TRY(cvt_grow(c->alloc, (void **)&c->cc, &c->cap_cc, need, sizeof(double)));
    double *pts = c->cc;
    cvt_idx *st = (cvt_idx *)(void *)(c->cc + 2 * n), *id = st + nbk + 1;
    *count = id + n;
    /* the marks are cleared when a flood first needs them (marks_ready) */
    B->vmark = *count + n, B->tmark = B->vmark + n + 1;
    B->fdiff = (int32_t *)(void *)(B->tmark + nt), B->fsum = (uint32_t *)(void *)(B->fdiff + nbt);
    B->gdiff = (int32_t *)(void *)(B->fsum + nbt), B->gsum = (uint32_t *)(void *)(B->gdiff + nbf);
    B->ckey = B->gsum + nbf, B->vcell = B->ckey + nt;
    B->tc = c->cc + 2 * n + (words + 1) / 2;
    B->tstate = (unsigned char *)(void *)(B->tc + 2 * nt);
    memset(B->tstate, 0, nt);
    gr->start = st, gr->id = id, gr->xy = pts;
    if (!fill) return CVT_OK;
    memset(st, 0, (nbk + 1) * sizeof *st);
    const double *xy = dt->xy;
    /* the bucket of each point is kept in id[] until the placement */
    for (size_t i = 0; i < n; i++) {
        if (dt->dup_of[i] != i) continue;
        size_t bx = bucket_x(gr, xy[2 * i]), by = bucket_y(gr, xy[2 * i + 1]);
        size_t b = by * gr->nx + bx;
        id[i] = (cvt_idx)b;
        B->vcell[i] = (uint32_t)((by >> CERT_SHIFT) * B->cnx + (bx >> CERT_SHIFT));
        st[b + 1]++;
    }
    for (size_t b = 0; b < nbk; b++) st[b + 1] += st[b];
    /* place with st[b] as the cursor, in generator order (a bucket holds
     * about one point, so the order inside one hardly matters; generator
     * order reads memory in order, where insertion order jumped: 19 -> 5
     * ns a point), then shift back; the bucket numbers move to count[]
     * first, since id[] is overwritten */
    uint32_t *bk = *count;
    memcpy(bk, id, n * sizeof *bk);
    for (size_t i = 0; i < n; i++) {
        if (dt->dup_of[i] != i) continue;
        size_t q = st[bk[i]]++;
        pts[2 * q] = xy[2 * i], pts[2 * q + 1] = xy[2 * i + 1];
        id[q] = (cvt_idx)i;
    }
    for (size_t b = nbk; b > 0; b--) st[b] = st[b - 1];
    st[0] = 0;
    return CVT_OK;
}

/* The boxes of the grid's buckets and columns (grid.bb, grid.cb), in
 * c->gbox, for cell_of's scan of large boxes (scan_boxes).  Made when the
 * certificate gives up (ties everywhere: points on lines, lattices),
 * where such boxes come. */
static cvt_status grid_boxes(builder *B)
{
    grid *gr = &B->gr;
    cvt_cells *c = B->c;
    const size_t nbk = gr->nx * gr->ny, need = 4 * nbk + 2 * gr->nx;
    if (need > c->cap_gbox) CVT_TRY(cvt_grow(c->alloc, (void **)&c->gbox, &c->cap_gbox, need, sizeof(double)));
    double *bb = c->gbox, *cb = bb + 4 * nbk;
    for (size_t x = 0; x < gr->nx; x++) cb[2 * x] = INFINITY, cb[2 * x + 1] = -INFINITY;
    for (size_t k = 0; k < nbk; k++) {
        double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY;
        for (size_t q = gr->start[k]; q < gr->start[k + 1]; q++) {
            const double x = gr->xy[2 * q], y = gr->xy[2 * q + 1];
            xl = x < xl ? x : xl, xh = x > xh ? x : xh;
            yl = y < yl ? y : yl, yh = y > yh ? y : yh;
        }
        bb[4 * k] = xl, bb[4 * k + 1] = xh, bb[4 * k + 2] = yl, bb[4 * k + 3] = yh;
        double *col = cb + 2 * (k % gr->nx);
        col[0] = xl < col[0] ? xl : col[0], col[1] = xh > col[1] ? xh : col[1];
    }
    gr->bb = bb, gr->cb = cb;
    return CVT_OK;
}

/* 0 when (x, y) (relative to the generator) lies outside every square of
 * the dual polygon's centres grown by 4 tol: then it is strictly farther
 * than the generator from every point of the polygon's boundary
 * (inside_all says why), so it takes nothing from the polygon (star-
 * shaped), whatever the tie rule, nor from the smaller polygons cuts make
 * of it. */
static inline int near_edges(const builder *B, double x, double y)
{
    const double t4 = 4 * B->tol;
    v4l in = {0, 0, 0, 0};
    for (size_t q = 0; q < B->neb; q += 4) {
        in |= (load4(B->ebx0 + q) - t4 <= x) & (load4(B->ebx1 + q) + t4 >= x) &
              (load4(B->eby0 + q) - t4 <= y) & (load4(B->eby1 + q) + t4 >= y);
    }
    return (in[0] | in[1] | in[2] | in[3]) != 0;
}

/* 1 when the generator j at (dx, dy) from x_i takes nothing from a
 * polygon inside the octagon, up to the clipping's tolerance, by the
 * octagon's sides alone (no chain).  An aligned j (dx or dy zero) owns the
 * half-plane beyond the line halfway (the tie rule), which the polygon
 * must not cross by more than tol (octagon_inside's test of that line).
 * Any other j takes y only if |y - x_j| < |y| or the two are equal (a set
 * of no area: their bisector is a curve), and |y - x_j| >= dx - y_x >= |y|
 * wherever dx >= y_x + |y| = max(2 y_x, y_x + y_y, y_x - y_y, 0)
 * (danger_box's sides, likewise on the other three); with dx short of the
 * polygon's largest y_x + |y| by at most 2 tol, what j could take is a
 * sliver within tol of the polygon's side, which the clipping's tolerance
 * leaves alone too.  Points at just that reach are the usual case on
 * lines of shared coordinates, where cells end on the line halfway to the
 * next one: each of them had its chain made and tested. */
static inline __attribute__((always_inline)) int cannot_reach(const octagon *o, double dx,
                                                              double dy, double tol)
{
    const double *s = o->s, t2 = 2 * tol;
#define MAX2(a, b) ((a) > (b) ? (a) : (b))
#define MAX4(a, b, c, d) MAX2(MAX2(a, b), MAX2(c, d))
    if (dy == 0) return dx > 0 ? dx + t2 >= 2 * s[0] : dx < 0 && t2 - dx >= 2 * s[1];
    if (dx == 0) return dy > 0 ? dy + t2 >= 2 * s[2] : t2 - dy >= 2 * s[3];
    return (dx > 0 && dx + t2 >= MAX4(2 * s[0], s[4], s[5], 0.0)) ||
           (dx < 0 && t2 - dx >= MAX4(2 * s[1], s[6], s[7], 0.0)) ||
           (dy > 0 && dy + t2 >= MAX4(2 * s[2], s[4], s[6], 0.0)) ||
           (dy < 0 && t2 - dy >= MAX4(2 * s[3], s[5], s[7], 0.0));
#undef MAX4
#undef MAX2
}

/* Cuts *a by D_ij, j = the generator at xj, unless the octagon (of *a, or
 * of a polygon holding it) shows that j takes nothing.  *cut says if the
 * polygon may have changed. */
static inline cvt_status cut_by(builder *B, poly *a, poly *b, const double *g, const double *xj,
                                octagon *o, int *cut)
{
    chain ch;
    *cut = 0;
    if (o && B->neb && !near_edges(B, xj[0] - g[0], xj[1] - g[1])) return CVT_OK;
    if (o && !B->oct_ok) octagon_of(a, o), B->oct_ok = 1;
    if (o && cannot_reach(o, xj[0] - g[0], xj[1] - g[1], B->tol)) return CVT_OK;
    make_chain(g, xj, g[0], g[1], &ch);
    if (o && octagon_inside(o, &ch, B->tol)) return CVT_OK;
    CVT_TRY(room_for_cut(B->c, a, b));
    *cut = clip_dominance(a, b, &ch, B->tol, o == NULL);
    return CVT_OK;
}

/* 1 when j is among l[0..m], read eight at a time up to the block that
 * holds l[m]: l[m..m + 8) must be readable and hold no id to be found but
 * the generator's own (cell_of pads the ring so, with its generator, which
 * is then found too). */
typedef uint32_t v8u __attribute__((vector_size(32)));

static inline int in_list(const cvt_idx *l, size_t m, cvt_idx j)
{
    v8u f = {0, 0, 0, 0, 0, 0, 0, 0};
    for (size_t e = 0; e <= m; e += 8) {
        v8u v;
        memcpy(&v, l + e, sizeof v);
        f |= (v8u)(v == j);
    }
    v4l g;
    memcpy(&g, &f, sizeof g);
    return ((g[0] | g[1]) | (g[2] | g[3])) != 0;
}

/* The certificate by a flood over the triangulation, for cells whose
 * danger box holds too many grid points (dense clusters): it crosses every
 * triangle whose box meets the danger box (as it shrinks), and cuts by each
 * vertex met inside it.  c->fan[0..m) is the 1-ring, already cut; the
 * flood's stack goes above it. */
static cvt_status flood(builder *B, cvt_idx i, uint32_t s, cvt_idx seed, size_t m, poly *a,
                        poly *b, octagon *o, double box[4])
{
    const cvt_dt *dt = B->dt;
    cvt_cells *c = B->c;
    const double *xy = dt->xy, *g = xy + 2 * (size_t)i;
    const double gx = g[0], gy = g[1];
    const cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    const size_t nt = dt->n_tri;
    if (!B->marks_ready) {
        /* the marks are cleared on the build's first flood */
        memset(B->vmark, 0, (dt->n_points + 1 + nt) * sizeof *B->vmark);
        B->marks_ready = 1;
    }
    B->vmark[i] = s;
    for (size_t e = 0; e < m; e++) B->vmark[c->fan[e]] = s;
    size_t top = m;
    c->fan[top++] = seed;
    B->tmark[seed] = s;
    while (top > m && a->n) {
        cvt_idx t = c->fan[--top];
        const cvt_idx *v = tv + 3 * (size_t)t;
        double px[3], py[3];
        for (int e = 0; e < 3; e++)
            px[e] = xy[2 * (size_t)v[e]] - gx, py[e] = xy[2 * (size_t)v[e] + 1] - gy;
        if ((px[0] < box[0] && px[1] < box[0] && px[2] < box[0]) ||
            (px[0] > box[1] && px[1] > box[1] && px[2] > box[1]) ||
            (py[0] < box[2] && py[1] < box[2] && py[2] < box[2]) ||
            (py[0] > box[3] && py[1] > box[3] && py[2] > box[3]))
            continue;
        for (int e = 0; e < 3; e++) {
            cvt_idx w = v[e];
            if (B->vmark[w] == s) continue;
            B->vmark[w] = s;
            if (px[e] < box[0] || px[e] > box[1] || py[e] < box[2] || py[e] > box[3]) continue;
            int cut;
            CVT_TRY(cut_by(B, a, b, g, xy + 2 * (size_t)w, o, &cut));
            if (cut) octagon_of(a, o), danger_box(o, 4 * B->tol, box);
        }
        if (top + 3 >= c->cap_fan) CVT_TRY(CVT_GROW(c->alloc, c->fan, c->cap_fan, 2 * top + 16));
        for (int e = 0; e < 3; e++) {
            cvt_idx nb = ta[3 * (size_t)t + e];
            if (nb >= nt || B->tmark[nb] == s) continue;
            B->tmark[nb] = s;
            c->fan[top++] = nb;
        }
    }
    return CVT_OK;
}

/* The clipping path: the domain polygon cut by D_ij for each j of the
 * 1-ring c->fan[0..m), nearest first (the ring is reordered so), with the
 * radius of security: with R the polygon's current reach, for y in it and
 * |x_j - x_i| > 2R, |y - x_j| >= |x_j - x_i| - |y - x_i| > 2R - R >=
 * |y - x_i|, so j takes nothing (R only shrinks as cuts are made). */
static cvt_status ring_cut(builder *B, const double *g, size_t m, poly *a, poly *b)
{
    const cvt_domain *dom = B->dom;
    cvt_cells *c = B->c;
    const double *xy = B->dt->xy;
    const double tol = B->tol, gx = g[0], gy = g[1];
    /* nearest first (insertion sort: the ring is short), so that the
     * polygon shrinks early */
    for (size_t e = 1; e < m; e++) {
        cvt_idx j = c->fan[e];
        double d = linf(xy[2 * (size_t)j] - gx, xy[2 * (size_t)j + 1] - gy);
        size_t r = e;
        while (r > 0) {
            cvt_idx h = c->fan[r - 1];
            if (linf(xy[2 * (size_t)h] - gx, xy[2 * (size_t)h + 1] - gy) <= d) break;
            c->fan[r] = h;
            r--;
        }
        c->fan[r] = j;
    }
    size_t nd = dom->loop_start[1];
    poly_reset(a);
    for (size_t q = 0; q < nd; q++) emit(a, dom->x[q] - gx, dom->y[q] - gy, tol);
    finish(a, tol);
    /* R is brought up to date only when it could stop the loop: a stale
     * (larger) R just lets a neighbour that takes nothing cut, which
     * changes nothing */
    double R = reach(a);
    int cut, fresh = 1;
    for (size_t e = 0; e < m && a->n; e++) {
        const double *xj = xy + 2 * (size_t)c->fan[e];
        double d = linf(xj[0] - gx, xj[1] - gy);
        if (d > 2 * R + tol && !fresh) R = reach(a), fresh = 1;
        if (d > 2 * R + tol) break;
        CVT_TRY(cut_by(B, a, b, g, xj, NULL, &cut));
        fresh = 0;
    }
    return CVT_OK;
}

/* The dual path.  Most cells are made without clipping, from the fan of
 * the triangulation: with x_i at the origin and j_0 .. j_{m-1} the 1-ring
 * in counter-clockwise order, c_e is the centre of the circumsquare of
 * (x_i, j_e, j_{e+1}), and the candidate polygon P walks the bisector chain
 * of (i, j_e) from c_{e-1} to c_e through the bends between them.  P is
 * taken only when it proves to be D_{i,j_0} n .. n D_{i,j_{m-1}} itself,
 * which is what the clipping of the 1-ring gives, by these checks (all
 * up to the clipping's tolerances):
 *   - each c_e lies on the chains of j_e and j_{e+1}, and each chain is
 *     walked forwards (u, its counter-clockwise parameter, grows), so every
 *     edge of P lies on the bisector of i and a ring vertex;
 *   - every edge turns counter-clockwise about the origin and P winds once
 *     around it: P is star-shaped about the origin;
 *   - P lies in every D_{i,j_e} (inside_all: no ring vertex in the squares
 *     the points of an edge are the centres of, or the tie rule's
 *     half-plane) and strictly inside the domain.
 * Then P is in the intersection, and nothing of the intersection is
 * outside P: a ray from the origin leaves P across the chain of some j_e,
 * and beyond that point it is outside D_{i,j_e} (D is star-shaped about the
 * origin, its boundary crossed once).  Nothing here asks the triangulation
 * to be L-inf Delaunay: a fan that is not fails a check (or is caught by
 * the certificate, which runs on P as on a clipped polygon).  Open fans,
 * ties that leave a square sliding or no square at all, and anything else
 * unusual go to the clipping. */

/* Counter-clockwise parameter along a chain: the middle piece's heading
 * (-ny, nx), which every piece advances along. */
static inline double chain_u(const chain *ch, double x, double y)
{
    int m = ch->np == 3 ? 1 : 0;
    return -ch->ny[m] * x + ch->nx[m] * y;
}

/* 1 when (x, y) lies on the chain, up to the line's tolerance; *u its
 * parameter; ub: the parameters of the bends. */
static inline int on_chain(const chain *ch, const double *ub, double x, double y, double tol,
                           double *u)
{
    double uu = chain_u(ch, x, y);
    /* the piece, without branches (ub[0] <= ub[1]: the bends come in
     * counter-clockwise order) */
    int p = (ch->np == 3) * ((uu >= ub[0]) + (uu > ub[1]));
    *u = uu;
    return fabs(ch->nx[p] * x + ch->ny[p] * y - ch->c[p]) <= piece_tol(ch, p, tol);
}

/* The centre of the smallest square with the origin, p and q on its
 * boundary, when it is unique (pred_linf.c, section 5: the middle point of
 * the wide direction on the top or the bottom side); 0 otherwise.  Rounded
 * arithmetic: the result is only a candidate, checked by on_chain. */
static inline __attribute__((always_inline)) int centre3(double px, double py, double qx,
                                                          double qy, double *cx, double *cy)
{
    /* (x, y) pairs in vectors, lane by lane the scalar expressions:
     * x0 = min(p, q, 0) as px < qx ? px : qx, then x0 < 0 ? x0 : 0, and
     * x1 = px < qx ? qx : px, then x1 > 0 ? x1 : 0 */
    typedef double v2d __attribute__((vector_size(16)));
    typedef long long v2l __attribute__((vector_size(16)));
    const v2d zero = {0, 0}, half = {0.5, 0.5};
    const v2l swap = {1, 0};
    const v2d pa = {px, py}, qa = {qx, qy};
    v2l lt = pa < qa;
    v2d a0 = (v2d)(((v2l)pa & lt) | ((v2l)qa & ~lt)), a1 = (v2d)(((v2l)qa & lt) | ((v2l)pa & ~lt));
    v2l neg = a0 < zero, pos = a1 > zero;
    a0 = (v2d)((v2l)a0 & neg), a1 = (v2d)((v2l)a1 & pos);
    v2d d = a1 - a0;
    double w = d[0], h = d[1];
    if (w == h && w > 0) {
        /* the box itself (any middle point is on its boundary, or there
         * is no circumsquare, which on_chain then finds) */
        v2d c = half * a0 + half * a1;
        *cx = c[0], *cy = c[1];
        return 1;
    }
    /* in the wide direction A (the other one B) the one point strictly
     * between the extremes (p first, then q, then the origin); its B
     * coordinate m, on a side (the far one first).  Which case comes is a
     * coin toss for the branch predictor, so both are computed, lane 0
     * with A = x, lane 1 with A = y, and the answer picked by masks. */
    const v2d b0 = __builtin_shuffle(a0, swap), b1 = __builtin_shuffle(a1, swap);
    const v2d pb = __builtin_shuffle(pa, swap), qb = __builtin_shuffle(qa, swap);
    v2l mp = (pa > a0) & (pa < a1), mq = (qa > a0) & (qa < a1), mo = neg & pos;
    /* p's B coordinate, else q's, else the origin's +0 */
    v2d m = (v2d)(((v2l)pb & mp) | ((v2l)qb & ~mp & mq));
    v2d s = half * (a1 - a0);
    v2l top = m == b1, bot = m == b0;
    v2d lo = b0 + s, hi = b1 - s;
    v2d cb = (v2d)(((v2l)hi & top) | ((v2l)lo & ~top));
    v2d ca = half * a0 + half * a1;
    v2l ok = (mp | mq | mo) & (top | bot);
    /* lane 0 gives (ca, cb), lane 1 (cb, ca) */
    const long long lane = -(long long)!(w > h);
    const v2l sel = {lane, lane};
    v2d r0 = __builtin_shuffle(ca, cb, (v2l){0, 2}), r1 = __builtin_shuffle(cb, ca, (v2l){1, 3});
    v2d r = (v2d)(((v2l)r1 & sel) | ((v2l)r0 & ~sel));
    *cx = r[0], *cy = r[1];
    return ((ok[1] & lane) | (ok[0] & ~lane)) != 0;
}

/* P inside every D_{i,j_e}.  A chain of one piece (aligned or diagonal
 * pair, the tie rule's line) is a half-plane: every vertex inside it.  For
 * the others D_{i,j} = { y : |y| <= |y - x_j| } (no ties: the equidistant
 * set is the chain), so P is inside when x_j is strictly inside none of the
 * squares S(y) = { z : |z - y| < |y| } of the points y of its boundary (a
 * ray from the origin leaves D_{i,j} once, so a boundary inside D_{i,j}
 * holds P inside).  Those squares are covered by the m squares of the
 * centres c_e alone:
 *   - the edges of P from c_{e-1} to c_e walk the bisector of i and j_e,
 *     and every y on a bisector of i and j has both on the boundary of its
 *     square;
 *   - along a 45-degree piece (a ray, or the line of a diagonal pair on
 *     either side of the midpoint) the centre moves at 45 degrees and |y|
 *     grows at the same rate away from the bend (the midpoint): the
 *     squares share a corner and are nested, the larger the farther;
 *   - along an axis-parallel piece (the middle piece, or the tie rule's
 *     line within half the pair's distance of the midpoint) |y| is
 *     constant and the squares are translates by less than their side (by
 *     | |dx| - |dy| | < max(|dx|, |dy|)), whose union is that of the two end
 *     squares (for the tie rule's line, by exactly the side: the closed
 *     ones, and the tests below are closed up to 4 tol); beyond that the
 *     tie rule's line is a 45-degree-like case: nested squares, one side
 *     fixed;
 * so the squares of a piece are covered by those of its two ends, the
 * square of a bend by that of the centre beyond it on the longer piece
 * (the ray), and the squares of an edge of P by S(c_{e-1}) u S(c_e).
 * P's computed vertices are within tol of the exact chains (on_chain), so
 * the squares move by at most 2 tol; tests are made up to 4 tol.  The
 * squares' boxes are kept in B for the certificate (near_edges), and their
 * bounding box, grown by 4 tol, is the certificate's danger box *box.
 * rx, ry: the ring, cx, cy: the centres, all relative to x_i. */
static int inside_all(builder *B, const poly *a, const chain *ch, const double *rx,
                      const double *ry, const double *cx, const double *cy, size_t m,
                      double tol, double box[4])
{
    size_t n = a->n;
    const double *X = a->x, *Y = a->y;
    double jx[DUAL_MAX + 3], jy[DUAL_MAX + 3];
    size_t k = 0;
    for (size_t e = 0; e < m; e++) {
        const chain *h = ch + e;
        if (h->np == 3) {
            jx[k] = rx[e], jy[k] = ry[e], k++;
            continue;
        }
        double nx = h->nx[0], ny = h->ny[0], c = h->c[0], tl = piece_tol(h, 0, tol);
        for (size_t q = 0; q < n; q++)
            if (nx * X[q] + ny * Y[q] - c > tl) return 0;
    }
    /* the squares of the centres, kept for the certificate (near_edges) */
    double bx0 = 0, bx1 = 0, by0 = 0, by1 = 0;
    for (size_t e = 0; e < m; e++) {
        double r = linf(cx[e], cy[e]);
        double l = cx[e] - r, h = cx[e] + r, d = cy[e] - r, u = cy[e] + r;
        B->ebx0[e] = l, B->ebx1[e] = h, B->eby0[e] = d, B->eby1[e] = u;
        bx0 = l < bx0 ? l : bx0, bx1 = h > bx1 ? h : bx1;
        by0 = d < by0 ? d : by0, by1 = u > by1 ? u : by1;
    }
    const double t4 = 4 * tol;
    box[0] = bx0 - t4, box[1] = bx1 + t4, box[2] = by0 - t4, box[3] = by1 + t4;
    size_t nb = m;
    for (; nb % 4; nb++) B->ebx0[nb] = B->eby0[nb] = INFINITY, B->ebx1[nb] = B->eby1[nb] = -INFINITY;
    if (k == 0) {
        B->neb = nb;
        return 1;
    }
    /* four ring vertices at a time; the padding lies outside every box */
    for (; k % 4; k++) jx[k] = INFINITY, jy[k] = INFINITY;
    v4l bad = {0, 0, 0, 0};
    for (size_t q = 0; q < m; q++) {
        double lx = B->ebx0[q] + t4, hx = B->ebx1[q] - t4;
        double ly = B->eby0[q] + t4, hy = B->eby1[q] - t4;
        for (size_t e = 0; e < k; e += 4) {
            v4d u = load4(jx + e), v = load4(jy + e);
            bad |= (u > lx) & (u < hx) & (v > ly) & (v < hy);
        }
    }
    if (bad[0] | bad[1] | bad[2] | bad[3]) return 0;
    B->neb = nb;
    return 1;
}

/* P strictly inside a convex polygon domain (by more than tol, every edge
 * counter-clockwise); g: the generator. */
static int inside_domain(const builder *B, const poly *a, const double *g)
{
    const cvt_domain *dom = B->dom;
    const double tol = B->tol;
    size_t nd = dom->loop_start[1];
    for (size_t k = 0, l = nd - 1; k < nd; l = k++) {
        double ex = dom->x[k] - dom->x[l], ey = dom->y[k] - dom->y[l];
        double ox = dom->x[l] - g[0], oy = dom->y[l] - g[1];
        double el = sqrt(ex * ex + ey * ey);
        for (size_t q = 0; q < a->n; q++)
            if (!(ex * (a->y[q] - oy) - ey * (a->x[q] - ox) > tol * el)) return 0;
    }
    return 1;
}

/* The edge of the dual polygon on the chain of (x_i, b) (g = x_i), from
 * the centre (x0, y0) to (x1, y1), both relative to x_i: 1 when both lie
 * on the chain (on_chain) and the walk goes forwards; the bends strictly
 * between them (w0, w1 say which of the two, in counter-clockwise order)
 * into (b0x, b0y), (b1x, b1y).  The same numbers as chain_at, on_chain and
 * chain_u give (each expression is theirs, less additions of zero and
 * products by zero, which change no value that is compared or kept), kept
 * in registers; of the chain only a one-piece line goes into *out (np,
 * and piece 0 for inside_all). */
static inline int dual_edge(const double *g, const double *b, double bx, double by, double x0,
                            double y0, double x1, double y1, double tol, chain *out, double *b0x,
                            double *b0y, double *b1x, double *b1y, int *w0, int *w1)
{
    /* (bx, by) = b - g rounded: its signs are those of the exact
     * differences, and |bx| is the rounded |b[0] - g[0]| either way */
    double mx = 0.5 * 0.0 + 0.5 * bx, my = 0.5 * 0.0 + 0.5 * by;
    int sx = (bx > 0) - (bx < 0), sy = (by > 0) - (by < 0);
    double fx = sx, fy = sy;
    int w = 0;
    if (sx != 0 && sy != 0) {
        double u = fabs(bx), v = fabs(by);
        w = u != v ? (u > v ? 1 : -1)
                   : cvt_cmp_diff(sx > 0 ? b[0] : g[0], sx > 0 ? g[0] : b[0], sy > 0 ? b[1] : g[1],
                                  sy > 0 ? g[1] : b[1]);
    }
    out->np = w == 0 ? 1 : 3;
    if (w == 0) {
        double c = fx * mx + fy * my, tl = (sx != 0 && sy != 0 ? SQRT2 : 1.0) * tol;
        out->nx[0] = fx, out->ny[0] = fy, out->c[0] = c;
        out->sc[0] = sx != 0 && sy != 0 ? SQRT2 : 1.0;
        double u0 = -fy * x0 + fx * y0, u1 = -fy * x1 + fx * y1;
        *w0 = *w1 = 0;
        *b0x = *b0y = *b1x = *b1y = 0;
        return (fabs(fx * x0 + fy * y0 - c) <= tl) & (fabs(fx * x1 + fy * y1 - c) <= tl) &
               !(u0 > u1 + tol);
    }
    double dx = fabs(bx), dy = fabs(by);
    /* the middle piece: x = mx (w > 0) or y = my, with its parameter u,
     * and the bends */
    double p0x, p0y, p1x, p1y, ua0, ua1, ub0, ub1, r0, r1;
    if (w > 0) {
        double s = 0.5 * (dx - dy);
        p0x = p1x = mx;
        p0y = sx > 0 ? my - s : my + s, p1y = sx > 0 ? my + s : my - s;
        ub0 = fx * p0y, ub1 = fx * p1y, ua0 = fx * y0, ua1 = fx * y1;
        double c1 = fx * mx;
        r0 = fx * x0 - c1, r1 = fx * x1 - c1;
    } else {
        double s = 0.5 * (dy - dx);
        p0y = p1y = my;
        p0x = sy < 0 ? mx - s : mx + s, p1x = sy < 0 ? mx + s : mx - s;
        ub0 = -fy * p0x, ub1 = -fy * p1x, ua0 = -fy * x0, ua1 = -fy * x1;
        double c1 = fy * my;
        r0 = fy * y0 - c1, r1 = fy * y1 - c1;
    }
    double c0 = fx * p0x + fy * p0y, c2 = fx * p1x + fy * p1y;
    const double t1 = 1.0 * tol, t2 = SQRT2 * tol;
    /* the piece of each centre: 0 before bend 0, 1 between, 2 after */
    int q0 = (ua0 >= ub0) + (ua0 > ub1), q1 = (ua1 >= ub0) + (ua1 > ub1);
    double d0 = fx * x0 + fy * y0 - (q0 == 0 ? c0 : c2);
    double d1 = fx * x1 + fy * y1 - (q1 == 0 ? c0 : c2);
    int ok0 = q0 == 1 ? fabs(r0) <= t1 : fabs(d0) <= t2;
    int ok1 = q1 == 1 ? fabs(r1) <= t1 : fabs(d1) <= t2;
    *b0x = p0x, *b0y = p0y, *b1x = p1x, *b1y = p1y;
    *w0 = (ub0 > ua0) & (ub0 < ua1), *w1 = (ub1 > ua0) & (ub1 < ua1);
    return ok0 & ok1 & !(ua0 > ua1 + tol);
}

/* dual_edge's results for the edges of a fan, dual_edges4 fills them. */
typedef struct edges4 {
    double p0x[EB_MAX], p0y[EB_MAX], p1x[EB_MAX], p1y[EB_MAX];
    long long w0[EB_MAX], w1[EB_MAX], ok[EB_MAX], slow[EB_MAX];
    long long back[EB_MAX]; /* on the chain at both ends, but walked backwards */
} edges4;

static inline v4d vsel(v4l m, v4d a, v4d b) { return (v4d)(((v4l)a & m) | ((v4l)b & ~m)); }

static inline v4d vabs(v4d x)
{
    const v4l k = {INT64_MAX, INT64_MAX, INT64_MAX, INT64_MAX};
    return (v4d)((v4l)x & k);
}

static inline void store4(double *p, v4d v) { memcpy(p, &v, sizeof v); }
static inline void store4l(long long *p, v4l v) { memcpy(p, &v, sizeof v); }

/* dual_edge on edges e .. e + 3: ring vertex (bx, by), from (x0, y0) to
 * (x1, y1), all relative to x_i.  Each lane computes dual_edge's
 * expressions for a three-piece chain, both cases (w > 0, w < 0) taken and
 * one kept by a mask, so every value is the one dual_edge gives.  A lane
 * whose chain is one piece or whose |dx| = |dy| needs the exact
 * comparison (aligned, diagonal, or a rounded tie) is marked slow, for
 * dual_edge itself. */
static inline void dual_edges4(const double *RX, const double *RY, const double *SX,
                               const double *SY, const double *EX, const double *EY, size_t e,
                               double tol, edges4 *E)
{
    const v4d zero = {0, 0, 0, 0}, half = {0.5, 0.5, 0.5, 0.5}, one = {1, 1, 1, 1};
    const v4d t1 = one * tol, t2 = (v4d){SQRT2, SQRT2, SQRT2, SQRT2} * tol;
    v4d bx = load4(RX + e), by = load4(RY + e);
    v4d x0 = load4(SX + e), y0 = load4(SY + e), x1 = load4(EX + e), y1 = load4(EY + e);
    v4d mx = 0.5 * zero + half * bx, my = 0.5 * zero + half * by;
    v4l gx = bx > zero, lx = bx < zero, gy = by > zero, ly = by < zero;
    v4d fx = (v4d)(gx & (v4l)one) - (v4d)(lx & (v4l)one);
    v4d fy = (v4d)(gy & (v4l)one) - (v4d)(ly & (v4l)one);
    v4d u = vabs(bx), v = vabs(by);
    v4l wp = u > v;
    v4l slow = ~(gx | lx) | ~(gy | ly) | (u == v);
    v4d s = half * vsel(wp, u - v, v - u);
    v4d ymn = my - s, ypl = my + s, xmn = mx - s, xpl = mx + s;
    v4d p0y = vsel(wp, vsel(gx, ymn, ypl), my), p1y = vsel(wp, vsel(gx, ypl, ymn), my);
    v4d p0x = vsel(wp, mx, vsel(ly, xmn, xpl)), p1x = vsel(wp, mx, vsel(ly, xpl, xmn));
    v4d sg = vsel(wp, fx, -fy), ta = vsel(wp, fx, fy);
    v4d ub0 = sg * vsel(wp, p0y, p0x), ub1 = sg * vsel(wp, p1y, p1x);
    v4d ua0 = sg * vsel(wp, y0, x0), ua1 = sg * vsel(wp, y1, x1);
    v4d c1 = ta * vsel(wp, mx, my);
    v4d r0 = ta * vsel(wp, x0, y0) - c1, r1 = ta * vsel(wp, x1, y1) - c1;
    v4d c0 = fx * p0x + fy * p0y, c2 = fx * p1x + fy * p1y;
    /* the piece of each centre: q = [u >= ub0] + [u > ub1] */
    v4l ge0 = ua0 >= ub0, gt0 = ua0 > ub1, ge1 = ua1 >= ub0, gt1 = ua1 > ub1;
    v4d d0 = fx * x0 + fy * y0 - vsel(~(ge0 | gt0), c0, c2);
    v4d d1 = fx * x1 + fy * y1 - vsel(~(ge1 | gt1), c0, c2);
    v4l mid0 = ge0 ^ gt0, mid1 = ge1 ^ gt1;
    v4l ok0 = (mid0 & (vabs(r0) <= t1)) | (~mid0 & (vabs(d0) <= t2));
    v4l ok1 = (mid1 & (vabs(r1) <= t1)) | (~mid1 & (vabs(d1) <= t2));
    v4l back = ua0 > ua1 + tol, ok = ok0 & ok1 & ~back;
    store4l(E->back + e, ok0 & ok1 & back);
    store4(E->p0x + e, p0x), store4(E->p0y + e, p0y);
    store4(E->p1x + e, p1x), store4(E->p1y + e, p1y);
    store4l(E->w0 + e, (ub0 > ua0) & (ub0 < ua1));
    store4l(E->w1 + e, (ub1 > ua0) & (ub1 < ua1));
    store4l(E->ok + e, ok);
    store4l(E->slow + e, slow);
}

/* The layout dual_poly reads: the ring relative to x_i in rx, ry [0, m),
 * the centres (relative to x_i) in cx, cy [1, m], centre e at e + 1 and
 * centre m - 1 again at 0, so that edge e runs from cx[e] to cx[e + 1].
 * pad_dual writes slot 0 and the padding dual_edges4's last block reads
 * (rx, ry up to the next multiple of 4, cx, cy one further), with finite
 * copies whose lanes are never read back.  Arrays of EB_MAX + 1. */
static inline void pad_dual(double *rx, double *ry, double *cx, double *cy, size_t m)
{
    cx[0] = cx[m], cy[0] = cy[m];
    size_t m4 = (m + 3) & ~(size_t)3;
    for (size_t e = m; e < m4; e++) rx[e] = rx[0], ry[e] = ry[0];
    for (size_t e = m + 1; e <= m4; e++) cx[e] = cx[m], cy[e] = cy[m];
}

/* The candidate polygon of the fan ring[0..m) (counter-clockwise, closed)
 * with the ring rx, ry and the centres cx, cy in pad_dual's layout into
 * *a, and the checks that need neither the squares nor the other
 * generators: the centres on the chains (made into ch[0..m)), walked
 * forwards, P star-shaped about the origin and strictly inside the domain.
 * 0 when one fails.  *three (unless NULL): 1 when every chain was seen to
 * have three pieces, so that no one-piece chain is left for inside_lines. */
static int dual_poly(builder *B, const double *g, const cvt_idx *ring, size_t m, poly *a,
                     chain *ch, const double *rx, const double *ry, const double *cx,
                     const double *cy, size_t *back, int *three)
{
    if (back) *back = m;
    if (three) *three = 0;
    const double *xy = B->dt->xy;
    const double tol = B->tol;
    /* at most 3 vertices a ring vertex, and the buffer holds 3 m + 4
     * (cell_of reserves more): no capacity test */
    if (3 * m + 4 > a->cap) return 0;
    /* the edges four at a time (dual_edges4): edge e from (SX, SY)[e] to
     * (EX, EY)[e] */
    const double *RX = rx, *RY = ry, *SX = cx, *SY = cy, *EX = cx + 1, *EY = cy + 1;
    size_t m4 = (m + 3) & ~(size_t)3;
    edges4 E;
    for (size_t e = 0; e < m4; e += 4) dual_edges4(RX, RY, SX, SY, EX, EY, e, tol, &E);
    /* the usual case: every edge a three-piece chain that passes (no lane
     * for dual_edge) */
    v4l good = {-1, -1, -1, -1};
    const v4l lane4 = {0, 1, 2, 3};
    for (size_t e = 0; e < m4; e += 4) {
        v4l okl, sl;
        memcpy(&okl, E.ok + e, sizeof okl);
        memcpy(&sl, E.slow + e, sizeof sl);
        good &= (okl & ~sl) | ~(lane4 + (long long)e < (long long)m);
    }
    double *PX = a->x, *PY = a->y;
    size_t nv = 0;
    int plain = (good[0] & good[1] & good[2] & good[3]) != 0;
    if (three) *three = plain;
    if (plain) {
        /* the loop below without its tests; the masks are 0 or -1 */
        for (size_t e = 0; e < m; e++) {
            ch[e].np = 3;
            PX[nv] = SX[e], PY[nv] = SY[e], nv++;
            PX[nv] = E.p0x[e], PY[nv] = E.p0y[e], nv -= (size_t)E.w0[e];
            PX[nv] = E.p1x[e], PY[nv] = E.p1y[e], nv -= (size_t)E.w1[e];
        }
    }
    for (size_t e = 0; e < m && !plain; e++) {
        double b0x = E.p0x[e], b0y = E.p0y[e], b1x = E.p1x[e], b1y = E.p1y[e];
        int w0 = E.w0[e] != 0, w1 = E.w1[e] != 0, ok = E.ok[e] != 0;
        ch[e].np = 3;
        if (E.slow[e])
            ok = dual_edge(g, xy + 2 * (size_t)ring[e], rx[e], ry[e], SX[e], SY[e], EX[e], EY[e],
                           tol, ch + e, &b0x, &b0y, &b1x, &b1y, &w0, &w1);
        if (!ok) {
            /* back: the first failing edge, when it is on its chain but
             * walked backwards (see flip_cell) */
            if (back && !E.slow[e] && E.back[e]) *back = e;
            return 0;
        }
        /* the wanted vertices in order: each written at nv, counted when
         * wanted */
        PX[nv] = SX[e], PY[nv] = SY[e], nv++;
        PX[nv] = b0x, PY[nv] = b0y, nv += (size_t)w0;
        PX[nv] = b1x, PY[nv] = b1y, nv += (size_t)w1;
    }
    /* emit_if's merge: a vertex within tol (both coordinates) of the last
     * one kept is dropped, and finish's, of the last with the first.  With
     * no two consecutive wanted vertices that close (the pair of the last
     * and the first included), the usual case, every one is kept, and the
     * star test below is made in the same pass; else the merge is made one
     * vertex after the other (the last one kept in registers) and the star
     * test on what it leaves.  Star-shaped: every edge counter-clockwise,
     * one turn; and (a box domain) strictly inside the domain.  Edges (q,
     * q + 1), four at a time, with vertex n a copy of vertex 0 (the buffers
     * run far past the polygon; lanes past n are masked) */
    const cvt_domain *dom = B->dom;
    const double x0 = dom->xmin - g[0] + tol, x1 = dom->xmax - g[0] - tol;
    const double y0 = dom->ymin - g[1] + tol, y1 = dom->ymax - g[1] - tol;
    const v4d tv = {tol, tol, tol, tol};
    const v4l lane = {0, 1, 2, 3};
    v4l near = {0, 0, 0, 0}, okv = {-1, -1, -1, -1}, turnv = {0, 0, 0, 0};
    PX[nv] = PX[0], PY[nv] = PY[0];
    for (size_t q = 0; q < nv; q += 4) {
        v4d px = load4(PX + q), py = load4(PY + q), x = load4(PX + q + 1), y = load4(PY + q + 1);
        v4l live = lane + (long long)q < (long long)nv;
        near |= (vabs(x - px) <= tv) & (vabs(y - py) <= tv) & live;
        okv &= ((px * y - py * x > 0) & (x > x0) & (x < x1) & (y > y0) & (y < y1)) | ~live;
        turnv += (py < 0) & (y >= 0) & live & 1;
    }
    size_t n = nv;
    if (near[0] | near[1] | near[2] | near[3]) {
        size_t k = 1;
        double lx = PX[0], ly = PY[0];
        for (size_t q = 1; q < nv; q++) {
            double x = PX[q], y = PY[q];
            int keep = !((fabs(x - lx) <= tol) & (fabs(y - ly) <= tol));
            PX[k] = x, PY[k] = y, k += (size_t)keep;
            lx = keep ? x : lx, ly = keep ? y : ly;
        }
        a->n = k;
        finish(a, tol);
        n = a->n;
        if (n < 3 || a->overflow || n + 4 > a->cap) return 0;
        double *X = a->x, *Y = a->y;
        X[n] = X[0], Y[n] = Y[0];
        okv = (v4l){-1, -1, -1, -1}, turnv = (v4l){0, 0, 0, 0};
        for (size_t q = 0; q < n; q += 4) {
            v4d px = load4(X + q), py = load4(Y + q), x = load4(X + q + 1), y = load4(Y + q + 1);
            v4l live = lane + (long long)q < (long long)n;
            okv &= ((px * y - py * x > 0) & (x > x0) & (x < x1) & (y > y0) & (y < y1)) | ~live;
            turnv += (py < 0) & (y >= 0) & live & 1;
        }
    }
    a->n = n;
    if (n < 3 || a->overflow || n + 4 > a->cap) return 0;
    int ok = (okv[0] & okv[1] & okv[2] & okv[3]) != 0;
    long long turns = turnv[0] + turnv[1] + turnv[2] + turnv[3];
    return ok && turns == 1 && (B->box || inside_domain(B, a, g));
}

/* The candidate polygon of the fan ring[0..m) (counter-clockwise, closed)
 * into *a, checked; 1 when it is D_{i,j_0} n .. n D_{i,j_{m-1}} (see the
 * comment above), 0 when the clipping must make the cell. */
static int dual_cell(builder *B, const double *g, const cvt_idx *ring, size_t m, poly *a,
                     double box[4])
{
    const double *xy = B->dt->xy;
    chain ch[DUAL_MAX];
    double cx[EB_MAX + 1], cy[EB_MAX + 1];
    if (m < 3 || m > DUAL_MAX) return 0;
    /* the ring relative to x_i, then the centres (pad_dual's layout): a
     * tie (a grid's sliding squares) fails here */
    double rx[EB_MAX + 1], ry[EB_MAX + 1];
    for (size_t e = 0; e < m; e++) {
        const double *p = xy + 2 * (size_t)ring[e];
        rx[e] = p[0] - g[0], ry[e] = p[1] - g[1];
    }
    for (size_t e = 0, f = 1; e < m; e++, f = f + 1 == m ? 0 : f + 1)
        if (!centre3(rx[e], ry[e], rx[f], ry[f], cx + 1 + e, cy + 1 + e)) return 0;
    pad_dual(rx, ry, cx, cy, m);
    if (!dual_poly(B, g, ring, m, a, ch, rx, ry, cx, cy, NULL, NULL)) return 0;
    return inside_all(B, a, ch, rx, ry, cx + 1, cy + 1, m, B->tol, box);
}

/* The state of triangle t (tstate), made for every triangle before the
 * cells: TRI_GOOD when its circumsquare is unique (centre3, computed
 * relative to its vertex 0, the centre kept in tc), no larger than 4 times
 * the domain's side, and
 * no generator but its three vertices lies in that square grown by 5 tol;
 * else TRI_BAD.  The grid holds every generator, and a square whose
 * buckets hold more than GRID_MAX_SCAN of them is TRI_BAD too (the cells
 * around it go the general way, whose flood fits dense clusters).
 *
 * Why a cell whose fan triangles are all TRI_GOOD needs neither the ring
 * test of inside_all nor the certificate: the square S(c_e) those use is
 * the computed centre c_e = (v0 - x_i) + tc (relative to x_i) with
 * radius |c_e|; the one here is centred at v0 + tc with radius r, the
 * largest distance to the three vertices.  Both differ from the exact
 * ones by a few roundings of numbers no larger than 5 times the domain's
 * side, that is by less than tol, so the square tested here grown by 5 tol
 * holds S(c_e) grown by 4 tol.  Then every generator off the ring is
 * outside every S(c_e) grown by 4 tol, where near_edges would have dropped
 * it, and a ring vertex is inside the square of no fan triangle but its
 * own two, where on_chain has put it on the boundary; so inside_all's ring
 * test passes and the certificate would cut nothing.  A square that holds
 * other generators is TRI_NEAR (flip_cell reads it).
 *
 * A triangle certify makes TRI_GOOD without this scan stands on less: its
 * exact closed square holds no generator but its three (and its centre in
 * tc is that square's, rounded).  The same argument made exactly says the
 * cell is the exact dual polygon: every generator off the ring lies
 * outside every closed exact square of the fan, so by inside_all's
 * covering it is strictly farther than x_i from every point of the
 * polygon's boundary, and a ring vertex lies outside the closed squares
 * of the fan triangles it is no vertex of.  The polygon made is that one
 * up to the roundings of its vertices; the ring test and the certificate,
 * run on it, could cut at most slivers of that size off it (generators
 * within tol of a square), which the output's tolerance holds either way. */
static inline __attribute__((always_inline)) unsigned tri_square(builder *B, cvt_idx t)
{
    const double *xy = B->dt->xy;
    const cvt_idx *v = B->dt->tri_v + 3 * (size_t)t;
    const double tol = B->tol;
    const grid *gr = &B->gr;
    const double *o = xy + 2 * (size_t)v[0];
    const double x0 = o[0], y0 = o[1];
    double px = xy[2 * (size_t)v[1]] - x0, py = xy[2 * (size_t)v[1] + 1] - y0;
    double qx = xy[2 * (size_t)v[2]] - x0, qy = xy[2 * (size_t)v[2] + 1] - y0;
    double cx, cy;
    unsigned st = TRI_BAD;
    if (centre3(px, py, qx, qy, &cx, &cy)) {
        double r = linf(cx, cy), rp = linf(cx - px, cy - py), rq = linf(cx - qx, cy - qy);
        r = r > rp ? r : rp, r = r > rq ? r : rq;
        if (r <= B->rmax) {
            const double R = r + 5 * tol, m = R + tol;
            /* the bucket range, bucket_x and bucket_y on the four sides
             * at once (the same expressions lane by lane) */
            const v4d side = {x0 + cx - m, x0 + cx + m, y0 + cy - m, y0 + cy + m};
            const v4d top = B->gtop;
            const v4d zero = {0, 0, 0, 0};
            v4d f = (side - B->gorg) * B->gin;
            f = vsel(f <= zero, zero, vsel(f >= top, top, f));
            v4l b = __builtin_convertvector(f, v4l);
            const size_t bx0 = (size_t)b[0], bx1 = (size_t)b[1], by0 = (size_t)b[2], by1 = (size_t)b[3];
            /* the three vertices are in the square (r is at least their
             * distance from the centre, their differences from vertex 0
             * are those above), so the square holds no other generator
             * when it holds three.  One slot at a time, (x, y) in a
             * vector (a row holds few: about two).  More than GRID_MAX_SCAN
             * slots: TRI_BAD. */
            typedef double v2d __attribute__((vector_size(16)));
            typedef long long v2l __attribute__((vector_size(16)));
            const v2d lo = {cx - R, cy - R}, hi = {cx + R, cy + R}, org = {x0, y0};
            long long inside = 0;
            size_t scan = 0;
            for (size_t y = by0; y <= by1; y++) {
                size_t q0 = gr->start[y * gr->nx + bx0], q1 = gr->start[y * gr->nx + bx1 + 1];
                scan += q1 - q0;
                if (scan > GRID_MAX_SCAN) break;
                for (size_t q = q0; q < q1; q++) {
                    v2d d;
                    memcpy(&d, gr->xy + 2 * q, sizeof d);
                    d -= org;
                    v2l k = (d >= lo) & (d <= hi);
                    inside -= k[0] & k[1];
                }
            }
            if (scan <= GRID_MAX_SCAN) st = inside == 3 ? TRI_GOOD : inside > 3 ? TRI_NEAR : TRI_BAD;
        }
    }
    B->tc[2 * (size_t)t] = cx, B->tc[2 * (size_t)t + 1] = cy;
    B->tstate[t] = (unsigned char)st;
    return st;
}

/* tri_square out of line, for the few triangles the certificate leaves
 * (the scanning loop of build_in_order has it inline) */
static __attribute__((noinline)) unsigned tri_scan(builder *B, cvt_idx t) { return tri_square(B, t); }

/* A difference table of (nx + 1) x (ny + 1) words made, in place, into
 * the coverage of each of the nx x ny cells (2D prefix sums). */
static void coverage(int32_t *D, size_t nx, size_t ny)
{
    const size_t w = nx + 1;
    for (size_t y = 0; y < ny; y++) {
        int32_t *row = D + y * w;
        for (size_t x = 1; x < nx; x++) row[x] += row[x - 1];
        if (y)
            for (size_t x = 0; x < nx; x++) row[x] += row[x - w];
    }
}

/* The failing edge from p to q: the buckets its bounding box meets (the
 * ranges bucket_x and bucket_y give) and the coarse cells that hold them
 * are added to the difference tables. */
static inline void mark_failing(builder *B, const double *p, const double *q)
{
    const grid *gr = &B->gr;
    const int px = p[0] < q[0], py = p[1] < q[1];
    size_t x0 = bucket_x(gr, px ? p[0] : q[0]), x1 = bucket_x(gr, px ? q[0] : p[0]);
    size_t y0 = bucket_y(gr, py ? p[1] : q[1]), y1 = bucket_y(gr, py ? q[1] : p[1]);
    size_t w = gr->nx + 1;
    int32_t *D = B->gdiff;
    D[y0 * w + x0]++, D[y0 * w + x1 + 1]--;
    D[(y1 + 1) * w + x0]--, D[(y1 + 1) * w + x1 + 1]++;
    x0 >>= CERT_SHIFT, x1 >>= CERT_SHIFT, y0 >>= CERT_SHIFT, y1 >>= CERT_SHIFT;
    w = B->cnx + 1, D = B->fdiff;
    D[y0 * w + x0]++, D[y0 * w + x1 + 1]--;
    D[(y1 + 1) * w + x0]--, D[(y1 + 1) * w + x1 + 1]++;
    B->nfail++;
}

/* The local certificate: every triangle's state and centre (tstate, tc),
 * with scans (tri_square) only near the edges it fails on (certify_block,
 * certify_tables, certify_states; certify runs them).
 *
 * Lemma.  Let every finite triangle t of a triangulation of the points
 * have a closed axis-parallel square S(t) with its three vertices on the
 * boundary, and call an interior edge ab, between t = (a, b, c) and t' =
 * (b, a, c') (both counter-clockwise), passing when c' lies outside S(t)
 * and c outside S(t'), both closed.  If S(t0) holds a vertex p other than
 * t0's three, a failing edge meets S(t0).
 *
 * Proof.  Nesting: for a passing edge, S(t) n H' lies in S(t'), H' the
 * open side of the line L = ab that holds c'.  If L supports S(t), that is
 * empty (c lies in S(t) off L).  Otherwise L meets the boundary of S(t) in
 * a and b only, which cut it into an arc A in H' and one in H (holding
 * c), and S(t) n H' lies in the convex hull of A's closure, so it is
 * enough that A lies in S(t').  The boundaries of two axis-parallel
 * squares meet in at most two connected pieces (they are homothets of one
 * convex set).  If a and b are in one piece, it holds a whole arc of the
 * boundary of S(t) from a to b: A (in S(t'), done) or the other one,
 * which would put c on the boundary of S(t').  If they are in two, the
 * rest of the boundary of S(t) is two open arcs, each inside or outside
 * S(t') throughout; the one holding c is outside, so if A had a point
 * outside S(t'), both would lie in that one arc, which would then cross L
 * elsewhere than at a or b.
 * Walk: take q inside t0 with the segment qp through no vertex but p.  It
 * crosses edges e_0, .., e_{k-1} from t0 to t_k, a triangle with vertex p,
 * each at an inner point, with p on the far side of each, and e_{k-1} is
 * the edge of t_k opposite p.  If all of them passed, p in S(t_i) would
 * give p in S(t_{i+1}) by nesting, and p, the apex of t_k across e_{k-1},
 * would lie in S(t_{k-1}), which that edge's test denies.  So one fails,
 * and it meets the segment, which lies in S(t0).  The squares need not be
 * unique or the smallest: ties are allowed everywhere.  (An exhaustive
 * check over all pairs of squares of sides 1 to 6 with integer low
 * corners in [-1, 6]^2, and all points of integer coordinates on their
 * boundaries, found no exception to the nesting step.)
 *
 * Here S(t) is the exact square of a triple whose smallest square is
 * unique (the in-square test's region with a grown side, cvt_pred.h; so
 * fl(W) != fl(H) and the middle point of the long axis is on a side line),
 * and tc is its centre, from the exact sides rounded; the tests are the
 * exact in-square test (its filter, then cvt_insquare_strict).  Every
 * other triangle is scanned now (tri_square) and its interior edges fail;
 * a hull edge is never crossed.  A certified triangle is TRI_GOOD when its
 * square's coarse cells meet no failing edge's box: then its exact closed
 * square holds no generator but its three.  On an L-inf Delaunay
 * triangulation of points in general position only a few edges near the
 * hull fail (triples there often have no circumsquare), so nearly every
 * triangle is TRI_GOOD without a scan. */

/* The certificate's first pass over triangles [t0, t1) (a block of
 * CERT_BLOCK, or the last one): each triangle's square and its apex tests,
 * or its scan; failing edges marked on B's tables.  Ties everywhere
 * (points on lines, on a lattice) fail most edges: past a mark for every
 * other triangle of the block the rest of it is scanned, each of their
 * interior edges marked, without the apex tests.  Blocks are fixed by
 * the triangles' slots alone, so the marks and states are the same
 * however the blocks are shared among threads. */
static void certify_block(builder *B, size_t t0, size_t t1)
{
    const cvt_dt *dt = B->dt;
    const double *xy = dt->xy;
    const cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    const size_t nt = dt->n_tri;
    static const double far[2] = {INFINITY, INFINITY};
    enum { TRI_AHEAD = 8 };
    const size_t give_up = B->nfail + (t1 - t0) / 2 + 64;
    for (size_t t = t0; t < t1; t++) {
        if (t + TRI_AHEAD < t1) {
            const cvt_idx *v = tv + 3 * (t + TRI_AHEAD);
            for (int k = 0; k < 3; k++) __builtin_prefetch(xy + 2 * (size_t)v[k]);
        }
        if (B->nfail > give_up) {
            for (; t < t1; t++) {
                const cvt_idx *v = tv + 3 * t;
                tri_scan(B, (cvt_idx)t);
                for (int k = 0; k < 3; k++)
                    if (ta[3 * t + (size_t)k] < nt)
                        mark_failing(B, xy + 2 * (size_t)v[NXT(k)], xy + 2 * (size_t)v[NXT(NXT(k))]);
            }
            return;
        }
        const cvt_idx *v = tv + 3 * t;
        const double *p0 = xy + 2 * (size_t)v[0], *p1 = xy + 2 * (size_t)v[1];
        const double *p2 = xy + 2 * (size_t)v[2];
        cvt_insquare_tri q;
        cvt_insquare_prepare(p0, p1, p2, &q);
        const double W = q.hi[0] - q.lo[0], H = q.hi[1] - q.lo[1];
        const int grown = (q.ext_lo[0] != W) | (q.ext_hi[0] != W) | (q.ext_lo[1] != H) |
                          (q.ext_hi[1] != H);
        if (!grown || !(0.5 * (W > H ? W : H) <= B->rmax)) {
            tri_scan(B, (cvt_idx)t);
            for (int k = 0; k < 3; k++)
                if (ta[3 * t + (size_t)k] < nt)
                    mark_failing(B, xy + 2 * (size_t)v[NXT(k)], xy + 2 * (size_t)v[NXT(NXT(k))]);
            continue;
        }
        /* the square's sides hi - ext_lo and lo + ext_hi, relative to p0 */
        B->tc[2 * t] = 0.5 * (((q.hi[0] - p0[0]) - q.ext_lo[0]) + ((q.lo[0] - p0[0]) + q.ext_hi[0]));
        B->tc[2 * t + 1] =
            0.5 * (((q.hi[1] - p0[1]) - q.ext_lo[1]) + ((q.lo[1] - p0[1]) + q.ext_hi[1]));
        {
            /* the coarse cell of p0, kept for the second pass (ckey): the
             * square lies within its side L of p0, which is on it, so
             * within the 3 x 3 cells about p0's when L (plus 2 tol) is at
             * most a cell's side; else the buckets are looked at there */
            const double L = W > H ? W : H;
            B->ckey[t] = L + 2 * B->tol <= B->cside ? B->vcell[v[0]] : UINT32_MAX;
        }
        B->tstate[t] = TRI_CERT;
        /* the apexes across the three edges: the vertex of u = ta[3t + k]
         * that is neither v[k + 1] nor v[k + 2], whose xor is that of v
         * and v[k]; a ghost's (the infinite vertex's) is a far point */
        const cvt_idx vx3 = v[0] ^ v[1] ^ v[2];
        const double *pd[3];
        for (int k = 0; k < 3; k++) {
            const cvt_idx u = ta[3 * t + (size_t)k];
            const cvt_idx *f = tv + 3 * (size_t)u;
            const cvt_idx d = f[0] ^ f[1] ^ f[2] ^ vx3 ^ v[k];
            pd[k] = u < nt ? xy + 2 * (size_t)d : far;
        }
        /* strictly outside the square, all three at once (the filter's
         * "out" test, lane by lane); else one by one, exactly */
        const v4d X = {pd[0][0], pd[1][0], pd[2][0], pd[2][0]};
        const v4d Y = {pd[0][1], pd[1][1], pd[2][1], pd[2][1]};
        const v4l out = ((q.hi[0] - X) > q.ext_lo[0]) | ((X - q.lo[0]) > q.ext_hi[0]) |
                        ((q.hi[1] - Y) > q.ext_lo[1]) | ((Y - q.lo[1]) > q.ext_hi[1]);
        if (out[0] & out[1] & out[2]) continue;
        for (int k = 0; k < 3; k++) {
            if (out[k]) continue;
            int sg = cvt_insquare_filter_tri(&q, pd[k]);
            if (sg == 0) sg = cvt_insquare_strict(p0, p1, p2, pd[k]);
            if (sg >= 0) mark_failing(B, xy + 2 * (size_t)v[NXT(k)], xy + 2 * (size_t)v[NXT(NXT(k))]);
        }
    }
}

/* Between the passes, on the tables of every block's marks: the coverage
 * of each coarse cell (coverage), then the cells within one of a covered
 * one (in fsum); the covered buckets' prefix sums (gsum). */
static void certify_tables(builder *B)
{
    const size_t w = B->cnx + 1;
    int32_t *D = B->fdiff;
    uint32_t *P = B->fsum;
    const size_t cnx = B->cnx, cny = B->cny;
    if (B->nfail) {
        coverage(D, cnx, cny);
        const size_t nx = B->gr.nx, ny = B->gr.ny, wf = nx + 1;
        const int32_t *G = B->gdiff;
        coverage(B->gdiff, nx, ny);
        uint32_t *S = B->gsum;
        memset(S, 0, wf * sizeof *S);
        for (size_t y = 0; y < ny; y++) {
            uint32_t *pr = S + (y + 1) * wf, *up = S + y * wf;
            const int32_t *row = G + y * wf;
            uint32_t run = 0;
            pr[0] = 0;
            for (size_t x = 0; x < nx; x++) {
                run += row[x] > 0;
                pr[x + 1] = up[x + 1] + run;
            }
        }
        for (size_t y = 0; y < cny; y++) {
            const int32_t *row = D + y * w;
            for (size_t x = 0; x < cnx; x++)
                P[y * cnx + x] = (row[x] > 0) | (x > 0 && row[x - 1] > 0) | (x + 1 < cnx && row[x + 1] > 0);
        }
        /* then across rows, one row of the horizontal pass kept aside in
         * D's (no longer needed) first row */
        uint32_t *prev = (uint32_t *)(void *)D;
        memset(prev, 0, cnx * sizeof *prev);
        for (size_t y = 0; y < cny; y++) {
            uint32_t *row = P + y * cnx;
            const uint32_t *next = y + 1 < cny ? row + cnx : NULL;
            for (size_t x = 0; x < cnx; x++) {
                uint32_t own = row[x];
                row[x] = own | prev[x] | (next ? next[x] : 0);
                prev[x] = own;
            }
        }
    }
}

/* The second pass over triangles [t0, t1): the certified triangles'
 * states, the coarse cells first, then, near a failing edge, the buckets
 * of a box about the square (its centre and reach from vertex 0, which
 * lies on it, plus 2 tol). */
static void certify_states(builder *B, size_t t0, size_t t1)
{
    const cvt_dt *dt = B->dt;
    const double *xy = dt->xy;
    const cvt_idx *tv = dt->tri_v;
    const uint32_t *P = B->fsum;
    const grid *gr = &B->gr;
    const size_t wf = gr->nx + 1;
    for (size_t t = t0; t < t1; t++) {
        if (B->tstate[t] != TRI_CERT) continue;
        const uint32_t k = B->ckey[t];
        if (B->nfail && (k == UINT32_MAX || P[k])) {
            const double *o = xy + 2 * (size_t)tv[3 * t];
            const double cx = o[0] + B->tc[2 * t], cy = o[1] + B->tc[2 * t + 1];
            const double m = linf(B->tc[2 * t], B->tc[2 * t + 1]) + 2 * B->tol;
            const v4d side = {cx - m, cx + m, cy - m, cy + m}, top = B->gtop, zero = {0, 0, 0, 0};
            v4d fb = (side - B->gorg) * B->gin;
            fb = vsel(fb <= zero, zero, vsel(fb >= top, top, fb));
            const v4l b = __builtin_convertvector(fb, v4l);
            const size_t x0 = (size_t)b[0], x1 = (size_t)b[1] + 1, y0 = (size_t)b[2], y1 = (size_t)b[3] + 1;
            const uint32_t *S = B->gsum;
            if (S[y1 * wf + x1] - S[y0 * wf + x1] - S[y1 * wf + x0] + S[y0 * wf + x0]) {
                tri_scan(B, (cvt_idx)t);
                continue;
            }
        }
        B->tstate[t] = TRI_GOOD;
        if (B->cert_out) B->cert_out[t] = 1;
    }
}

/* The certificate's blocks: CERT_BLOCK triangles (see certify_block). */
enum { CERT_BLOCK = 8192 };

/* The certificate's tables cleared (before the first pass). */
static void certify_clear(builder *B)
{
    memset(B->fdiff, 0, (B->cnx + 1) * (B->cny + 1) * sizeof *B->fdiff);
    memset(B->gdiff, 0, (B->gr.nx + 1) * (B->gr.ny + 1) * sizeof *B->gdiff);
    B->nfail = 0;
}

/* The certificate gives up, and every triangle is scanned, past a mark for
 * every other triangle. */
static int certify_gives_up(const builder *B) { return B->nfail > B->dt->n_tri / 2 + 64; }

/* Every triangle's state and centre (tstate, tc) by the local certificate
 * (the lemma above certify_block), in the calling thread; 0 when it gives
 * up, with every triangle that is not TRI_CERT scanned already. */
static int certify(builder *B)
{
    const size_t nt = B->dt->n_tri;
    certify_clear(B);
    for (size_t t = 0; t < nt; t += CERT_BLOCK) certify_block(B, t, t + CERT_BLOCK < nt ? t + CERT_BLOCK : nt);
    if (certify_gives_up(B)) return 0;
    if (B->nfail) certify_tables(B);
    certify_states(B, 0, nt);
    return 1;
}

/* A fan walked ahead of its cell: the ring and the triangles of a closed
 * fan of at most DUAL_MAX triangles; m = 0 when the fan is open or longer
 * (or anything is unusual), and cell_of walks it itself. */
typedef struct fan {
    cvt_idx ring[DUAL_MAX], tri[DUAL_MAX];
    /* vertex 0 of tri[e] (x_i, j_e, j_{e+1} counter-clockwise, x_i at
     * corner k) is x_i (k = 0), j_{e+1} (k = 1) or j_e (k = 2): org[e]
     * = 0, e + 2 or e + 1, its slot in dual_fast's ox */
    unsigned char org[DUAL_MAX];
    size_t m;
} fan;

/* The fast dual path: the walked fan F (ring, triangles tri[e] = (x_i,
 * j_e, j_{e+1})), each triangle TRI_GOOD; the polygon of their
 * centres (dual_poly) with, for each chain of one piece (the tie rule's
 * line, which inside_all tests as a half-plane), every vertex inside it.
 * 1 when that is the cell itself, certificate included (tri_square says
 * why); 0 when the general way must make it. */
/* The fan's one-piece chains (the tie rule's lines, which inside_all
 * tests as half-planes): 1 when every vertex of *a is inside each. */
static int inside_lines(const chain *ch, size_t m, const poly *a, double tol)
{
    for (size_t e = 0; e < m; e++) {
        const chain *h = ch + e;
        if (h->np == 3) continue;
        double nx = h->nx[0], ny = h->ny[0], c = h->c[0], tl = piece_tol(h, 0, tol);
        for (size_t q = 0; q < a->n; q++)
            if (nx * a->x[q] + ny * a->y[q] - c > tl) return 0;
    }
    return 1;
}

/* The fan of F with the edge (x_i, j_e) walked backwards (dual_poly): the
 * centres c_{e-1} and c_e of the triangles on either side both lie on the
 * chain of j_e, in the wrong order.  This is what four generators on one
 * square (or nearly) give, common after an L-inf Lloyd run: the fan's two
 * triangles have empty squares, but the cell is that of the other
 * diagonal, (j_{e-1}, j_{e+1}), and j_e takes nothing or a sliver.  So the
 * cell is made as the dual polygon of the ring without j_e, with the
 * centre c of (x_i, j_{e-1}, j_{e+1}) in place of the two, and every
 * generator in c's square grown by 5 tol (j_e among them, on its boundary)
 * but x_i, j_{e-1} and j_{e+1} cuts it (cut_by, exact).  The other squares
 * are those of TRI_GOOD triangles, which hold no other generator, so by
 * the argument at tri_square nothing else takes a part of it.  *done = 1
 * when the cell is made; 0 when the general way must make it (c not
 * unique, the polygon failing a check, a crowded square).  rx, ry, cx, cy:
 * the fan's ring and centres in pad_dual's layout. */
static cvt_status flip_cell(builder *B, const double *g, const fan *F, size_t e,
                            const double *rx, const double *ry, const double *cx,
                            const double *cy, poly *a, poly *b, int *done)
{
    const size_t m = F->m;
    const double tol = B->tol;
    const grid *gr = &B->gr;
    *done = 0;
    if (m < 4) return CVT_OK;
    /* the triangles kept must be TRI_GOOD */
    for (size_t k = 0; k < m; k++)
        if (k != e && k != (e + m - 1) % m && B->tstate[F->tri[k]] != TRI_GOOD) return CVT_OK;
    /* the ring from j_{e+1} round to j_{e-1}, and its centres: those of
     * the fan's triangles (j_k, j_{k+1}) for k = e+1 .. e-2, then c */
    cvt_idx ring[DUAL_MAX];
    double rx2[EB_MAX + 1], ry2[EB_MAX + 1], cx2[EB_MAX + 1], cy2[EB_MAX + 1];
    const size_t n2 = m - 1;
    for (size_t k = 0; k < n2; k++) {
        size_t o = (e + 1 + k) % m;
        ring[k] = F->ring[o], rx2[k] = rx[o], ry2[k] = ry[o];
        cx2[k + 1] = cx[o + 1], cy2[k + 1] = cy[o + 1];
    }
    const double dx = rx2[n2 - 1], dy = ry2[n2 - 1], fx = rx2[0], fy = ry2[0];
    double ccx, ccy;
    if (!centre3(dx, dy, fx, fy, &ccx, &ccy)) return CVT_OK;
    cx2[n2] = ccx, cy2[n2] = ccy;
    pad_dual(rx2, ry2, cx2, cy2, n2);
    chain ch[DUAL_MAX];
    if (!dual_poly(B, g, ring, n2, a, ch, rx2, ry2, cx2, cy2, NULL, NULL)) return CVT_OK;
    if (!inside_lines(ch, n2, a, tol)) return CVT_OK;
    /* the generators in c's square, relative to x_i */
    double r = linf(ccx, ccy), rd = linf(ccx - dx, ccy - dy), rf = linf(ccx - fx, ccy - fy);
    r = r > rd ? r : rd, r = r > rf ? r : rf;
    if (!(r <= B->rmax)) return CVT_OK;
    const double R = r + 5 * tol, mg = R + tol;
    const double lx = ccx - R, hx = ccx + R, ly = ccy - R, hy = ccy + R;
    size_t bx0 = bucket_x(gr, g[0] + ccx - mg), bx1 = bucket_x(gr, g[0] + ccx + mg);
    size_t by0 = bucket_y(gr, g[1] + ccy - mg), by1 = bucket_y(gr, g[1] + ccy + mg);
    size_t scan = 0;
    for (size_t y = by0; y <= by1; y++)
        scan += gr->start[y * gr->nx + bx1 + 1] - gr->start[y * gr->nx + bx0];
    if (scan > GRID_MAX_SCAN) return CVT_OK;
    const cvt_idx jd = ring[n2 - 1], jf = ring[0];
    const double *xy = B->dt->xy;
    octagon o;
    B->neb = 0, B->oct_ok = 0;
    for (size_t y = by0; y <= by1; y++) {
        size_t q1 = gr->start[y * gr->nx + bx1 + 1];
        for (size_t q = gr->start[y * gr->nx + bx0]; q < q1 && a->n; q++) {
            double px = gr->xy[2 * q] - g[0], py = gr->xy[2 * q + 1] - g[1];
            if (!(px >= lx && px <= hx && py >= ly && py <= hy)) continue;
            cvt_idx j = gr->id[q];
            if (j == jd || j == jf || xy + 2 * (size_t)j == g) continue;
            int cut;
            CVT_TRY(cut_by(B, a, b, g, gr->xy + 2 * q, &o, &cut));
            if (cut) octagon_of(a, &o);
        }
    }
    *done = a->n >= 3;
    return CVT_OK;
}

/* The fast dual path: the walked fan F (ring, triangles tri[e] = (x_i,
 * j_e, j_{e+1})), each triangle TRI_GOOD; the polygon of their centres
 * (dual_poly) with every vertex inside each one-piece chain (inside_lines);
 * a fan with TRI_NEAR triangles only through flip_cell.
 * *done = 1 when that is the cell itself, certificate included (tri_square
 * says why), or when flip_cell made it; else the general way must make it. */
static cvt_status dual_fast(builder *B, const double *g, const fan *F, poly *a, poly *b,
                            int *done)
{
    const cvt_idx *ring = F->ring, *tri = F->tri;
    const size_t m = F->m;
    const double *xy = B->dt->xy;
    const double tol = B->tol;
    chain ch[DUAL_MAX];
    /* the ring at ox + 1, after the origin (see below), and the centres, in
     * pad_dual's layout */
    double cx[EB_MAX + 1], cy[EB_MAX + 1], ox[EB_MAX + 2], oy[EB_MAX + 2];
    double *rx = ox + 1, *ry = oy + 1;
    *done = 0;
    if (m < 3 || m > DUAL_MAX) return CVT_OK;
    /* the ring first: tri_square then finds its vertices in cache */
    for (size_t e = 0; e < m; e++) {
        const double *p = xy + 2 * (size_t)ring[e];
        rx[e] = p[0] - g[0], ry[e] = p[1] - g[1];
    }
    rx[m] = rx[0], ry[m] = ry[0];
    /* vertex 0 of tri[e] is at ox[F->org[e]]: 0 (x_i), rx[e] or rx[e + 1];
     * the choice indexes the array (a coin toss for the predictor) */
    ox[0] = oy[0] = 0.0;
    for (size_t e = 0; e < m; e++) {
        size_t o = F->org[e];
        cx[e + 1] = ox[o] + B->tc[2 * (size_t)tri[e]];
        cy[e + 1] = oy[o] + B->tc[2 * (size_t)tri[e] + 1];
    }
    /* the states (made for every triangle before the cells): any TRI_BAD
     * sends the cell the general way */
    unsigned st = 0;
    for (size_t e = 0; e < m; e++) st |= B->tstate[tri[e]];
    if (st & TRI_BAD) return CVT_OK;
    int near = (st & TRI_NEAR) != 0;
    pad_dual(rx, ry, cx, cy, m);
    /* with a TRI_NEAR triangle the general way makes the cell, unless an
     * edge walks backwards (flip_cell) */
    size_t back;
    int three;
    if (!dual_poly(B, g, ring, m, a, ch, rx, ry, cx, cy, &back, &three))
        return back < m && near ? flip_cell(B, g, F, back, rx, ry, cx, cy, a, b, done) : CVT_OK;
    /* with no one-piece chain inside_lines has nothing to test */
    *done = !near && (three || inside_lines(ch, m, a, tol));
    return CVT_OK;
}

enum { BATCH = 4 }; /* walk_fans writes its four walks out */

/* The fans of ids[0..k) (CVT_NONE: none), walked side by side, so that the
 * loads of the k walks (each waits on the one before it) overlap; what the
 * cells will read of each ring vertex and triangle is asked for on the
 * way.  The ring comes as cell_of's own walk gives it. */
/* One step of walk q: from triangle *u about x_i, its ring vertex and
 * triangle into f at *m; *live = 0 when the walk is over (closed: back at
 * t0) or fails (open fan, too long, not x_i's triangle: *m = 0). */
static inline __attribute__((always_inline)) void fan_step(
    const cvt_idx *restrict tv, const cvt_idx *restrict ta, size_t nt, const double *xy,
    const double *tc, const unsigned char *ts, cvt_idx i, cvt_idx t0, cvt_idx *u, size_t *m,
    int *live, fan *restrict f)
{
    cvt_idx t = *u;
    size_t mm = *m;
    const cvt_idx *v = tv + 3 * (size_t)t;
    int e1 = v[1] == i, e2 = v[2] == i;
    if (t >= nt || !((v[0] == i) | e1 | e2) || mm == DUAL_MAX) {
        *m = 0, *live = 0;
        return;
    }
    int nk = 1 + e1 - e2;
    cvt_idx j = v[nk];
    f->ring[mm] = j, f->tri[mm] = t, *m = mm + 1;
    f->org[mm] = (unsigned char)((e1 | e2) * (1 + (int)mm + e1));
    __builtin_prefetch(xy + 2 * (size_t)j);
    __builtin_prefetch(tc + 2 * (size_t)t);
    __builtin_prefetch(ts + t);
    cvt_idx nx = ta[3 * (size_t)t + nk];
    *u = nx;
    *live = nx != t0;
}

static void walk_fans(const builder *B, const cvt_idx *ids, size_t k, fan *restrict F)
{
    const cvt_dt *dt = B->dt;
    const cvt_idx *restrict tv = dt->tri_v, *restrict ta = dt->tri_adj;
    const double *xy = dt->xy, *tc = B->tc;
    const unsigned char *ts = B->tstate;
    const size_t nt = dt->n_tri;
    /* each walk's state in scalars (the fans' stores cannot change them),
     * the four walks written out */
    cvt_idx t[BATCH], t0[BATCH], id[BATCH];
    size_t mm[BATCH];
    int live[BATCH];
    for (size_t q = 0; q < BATCH; q++) {
        mm[q] = 0, live[q] = 0, t[q] = t0[q] = 0, id[q] = CVT_NONE;
        if (q >= k) continue;
        cvt_idx i = ids[q];
        id[q] = i;
        if (i == CVT_NONE || dt->dup_of[i] != i) continue;
        t[q] = t0[q] = dt->vert_tri[i], live[q] = 1;
    }
    cvt_idx u0 = t[0], u1 = t[1], u2 = t[2], u3 = t[3];
    size_t m0 = 0, m1 = 0, m2 = 0, m3 = 0;
    int l0 = live[0], l1 = live[1], l2 = live[2], l3 = live[3];
    while (l0 | l1 | l2 | l3) {
        if (l0) fan_step(tv, ta, nt, xy, tc, ts, id[0], t0[0], &u0, &m0, &l0, F + 0);
        if (l1) fan_step(tv, ta, nt, xy, tc, ts, id[1], t0[1], &u1, &m1, &l1, F + 1);
        if (l2) fan_step(tv, ta, nt, xy, tc, ts, id[2], t0[2], &u2, &m2, &l2, F + 2);
        if (l3) fan_step(tv, ta, nt, xy, tc, ts, id[3], t0[3], &u3, &m3, &l3, F + 3);
    }
    mm[0] = m0, mm[1] = m1, mm[2] = m2, mm[3] = m3;
    for (size_t q = 0; q < k; q++) F[q].m = mm[q];
}

/* The grid's slot q as a candidate of the certificate of the cell of g
 * (polygon *a, ring c->fan[0..m), octagon *o, danger box box relative to
 * g): skipped outside the box (which shrinks as the polygon does) and when
 * on the ring or g itself (nearly all of them: the ring's vertices lie on
 * the dual polygon's squares), else cut by. */
static inline cvt_status candidate(builder *B, poly *a, poly *b, const double *g, size_t q,
                                   size_t m, octagon *o, double box[4])
{
    const grid *gr = &B->gr;
    double dx = gr->xy[2 * q] - g[0], dy = gr->xy[2 * q + 1] - g[1];
    if (dx < box[0] || dx > box[1] || dy < box[2] || dy > box[3]) return CVT_OK;
    /* at the box's very edge (lines of shared coordinates put whole lines
     * there): cannot_reach, before the ring is looked at */
    if (B->oct_ok && cannot_reach(o, dx, dy, B->tol)) return CVT_OK;
    if (in_list(B->c->fan, m, gr->id[q])) return CVT_OK;
    int cut;
    CVT_TRY(cut_by(B, a, b, g, gr->xy + 2 * q, o, &cut));
    if (cut) octagon_of(a, o), danger_box(o, 4 * B->tol, box);
    return CVT_OK;
}

/* 1 when every point of the box [x0, x1] x [y0, y1] (relative to the
 * generator, each side the rounded difference of a point's coordinate and
 * the generator's, so a point's own differences lie inside it) passes
 * cannot_reach with the octagon o: all of them on one side beyond the
 * reach there, or all on the generator's own vertical or horizontal line
 * beyond the reach along it (the aligned rule).  Differences are rounded
 * monotonically, so each point's test follows from the box's. */
static inline int box_cannot_reach(const octagon *o, double x0, double x1, double y0, double y1,
                                   double tol)
{
    const double *s = o->s, t2 = 2 * tol;
#define MAX2(a, b) ((a) > (b) ? (a) : (b))
#define MAX4(a, b, c, d) MAX2(MAX2(a, b), MAX2(c, d))
    if ((x0 > 0 && x0 + t2 >= MAX4(2 * s[0], s[4], s[5], 0.0)) ||
        (x1 < 0 && t2 - x1 >= MAX4(2 * s[1], s[6], s[7], 0.0)) ||
        (y0 > 0 && y0 + t2 >= MAX4(2 * s[2], s[4], s[6], 0.0)) ||
        (y1 < 0 && t2 - y1 >= MAX4(2 * s[3], s[5], s[7], 0.0)))
        return 1;
#undef MAX4
#undef MAX2
    if (x0 == 0 && x1 == 0) return (y0 > 0 && y0 + t2 >= 2 * s[2]) || (y1 < 0 && t2 - y1 >= 2 * s[3]);
    if (y0 == 0 && y1 == 0) return (x0 > 0 && x0 + t2 >= 2 * s[0]) || (x1 < 0 && t2 - x1 >= 2 * s[1]);
    return 0;
}

/* cell_of's scan of a large box (buckets bx0..bx1 x by0..by1), with the
 * grid's boxes: the columns at either end whose points all lie beyond the
 * reach are left out, and so is every bucket whose points all do
 * (box_cannot_reach, with the octagon of the moment); the other points go
 * to candidate in the order of the plain scan.  A point left out would
 * have passed cannot_reach there (the octagon only shrinks), so the cell
 * is the same, bit for bit.  On points along lines, where every cell is a
 * strip reaching the middle of the gap to the next line, the next lines'
 * columns and the far buckets of the cell's own line go at once. */
static cvt_status scan_boxes(builder *B, poly *a, poly *b, const double *g, size_t m, octagon *o,
                             double box[4], size_t bx0, size_t bx1, size_t by0, size_t by1)
{
    const grid *gr = &B->gr;
    const double tol = B->tol;
    if (!B->oct_ok) octagon_of(a, o), B->oct_ok = 1;
    while (bx1 > bx0) {
        const double *col = gr->cb + 2 * bx1;
        if (!(col[0] > col[1]) && !box_cannot_reach(o, col[0] - g[0], col[1] - g[0], -INFINITY, INFINITY, tol))
            break;
        bx1--;
    }
    while (bx0 < bx1) {
        const double *col = gr->cb + 2 * bx0;
        if (!(col[0] > col[1]) && !box_cannot_reach(o, col[0] - g[0], col[1] - g[0], -INFINITY, INFINITY, tol))
            break;
        bx0++;
    }
    for (size_t y = by0; y <= by1 && a->n; y++)
        for (size_t x = bx0, k = y * gr->nx + bx0; x <= bx1 && a->n; x++, k++) {
            size_t q = gr->start[k], q1 = gr->start[k + 1];
            if (q == q1) continue;
            const double *bb = gr->bb + 4 * k;
            if (box_cannot_reach(o, bb[0] - g[0], bb[1] - g[0], bb[2] - g[1], bb[3] - g[1], tol))
                continue;
            for (; q < q1 && a->n; q++) CVT_TRY(candidate(B, a, b, g, q, m, o, box));
        }
    return CVT_OK;
}

/* The cell of generator i (stamp s: its place in the order cells are made,
 * plus one), appended to c->vx, c->vy at *cur.
 *
 * 1. The 1-ring: the polygon of the dual path (dual_cell) when its checks
 *    pass, else the domain clipped by the ring (ring_cut).  Either way the
 *    polygon is the domain cut by D_ij for every j of the ring.
 * 2. The certificate: every generator that can take a part of the polygon
 *    lies in its danger box (danger_box, inside the square of radius 2R;
 *    for a dual polygon the box of its centres' squares, inside_all);
 *    those the grid holds there, outside the 1-ring, are tested (the dual
 *    polygon's squares, near_edges, then the octagon) and cut by.  Where
 *    the grid is too coarse for the local density the flood over the
 *    triangulation does the same.
 *    A dual polygon needs the certificate too: its checks prove it is the
 *    cut by the ring, and a farther generator takes a part of it exactly
 *    when it lies in one of the fan triangles' circumsquares (inside_all:
 *    those squares cover the squares of the boundary's points), that is
 *    when the fan is not L-inf Delaunay.  Here nothing has ruled that
 *    out (the fast path takes the cells certify or tri_square cleared),
 *    and the triangulation does not promise it on every input, so the
 *    scan stays; near_edges keeps its cost to the points it finds.
 *
 * Why the flood finds every vertex in the box Q: Q meets the convex hull
 * in a convex set holding x_i.  A vertex v in Q is joined to x_i by a
 * segment inside Q; the triangles that segment crosses (turning about a
 * vertex it passes through: those triangles hold that vertex, which is in
 * Q) all meet Q, hence have boxes that meet Q, and each shares an edge with
 * the next.  The flood starts in i's fan and crosses every edge of a
 * triangle whose box meets Q (the Q of that moment, never smaller than the
 * final one), so it walks every such chain to v.  Nothing here asks the
 * triangulation to be Delaunay in any norm. */
static cvt_status cell_of(builder *B, cvt_idx i, uint32_t s, size_t *cur, const fan *F)
{
    const cvt_dt *dt = B->dt;
    const cvt_domain *dom = B->dom;
    cvt_cells *c = B->c;
    const double tol = B->tol;
    const double *xy = dt->xy;
    const cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    const cvt_idx inf = CVT_DT_INF(dt);
    const size_t nt = dt->n_tri, limit = nt + dt->n_ghost;
    const double *g = xy + 2 * (size_t)i;
    const double gx = g[0], gy = g[1];

    /* the 1-ring, and one finite triangle of the fan to start a flood:
     * walked ahead (walk_fans) or here */
    cvt_idx t0 = dt->vert_tri[i], t = t0, seed = CVT_NONE;
    size_t m = 0;
    int closed = 1;
    if (F->m) {
        /* seed: the last finite triangle, as the walk below leaves it */
        m = F->m, seed = F->tri[m - 1];
    } else do {
        const cvt_idx *v = tv + 3 * (size_t)t;
        /* i's corner k without a branch (which one is a coin toss), and
         * the next one, NXT(k) = 1 + [k == 1] - [k == 2] */
        int e1 = v[1] == i, e2 = v[2] == i;
        CVT_ASSERT(((v[0] == i) | e1 | e2) && m <= limit);
        int nk = 1 + e1 - e2;
        if (t < nt) seed = t;
        else closed = 0;
        cvt_idx j = v[nk];
        if (j != inf) {
            if (m + 1 >= c->cap_fan) CVT_TRY(CVT_GROW(c->alloc, c->fan, c->cap_fan, 2 * m + 16));
            c->fan[m++] = j;
        }
        t = ta[3 * (size_t)t + nk];
    } while (t != t0);
    CVT_ASSERT(seed != CVT_NONE);
    size_t nd = dom->loop_start[1];
    size_t ms = (nd > 3 * m ? nd : 3 * m) + 64;
    /* cvt_cells_reserve_scratch's own test, made here: it rarely grows */
    if (2 * (2 * ms + 8) > c->cap_s || ms + 8 > c->cap_fan)
        CVT_TRY(cvt_cells_reserve_scratch(c, ms));
    poly a, b;
    CVT_TRY(halves(c, &a, &b));
    octagon o;
    double box[4];
    B->neb = 0, B->oct_ok = 0;
    if (F->m) {
        int made;
        CVT_TRY(dual_fast(B, g, F, &a, &b, &made));
        if (made) goto done;
        B->neb = 0, B->oct_ok = 0;
    }
    /* the ring (a walked one is copied now) padded with i (in_list; the
     * reserve above left room) */
    if (F->m) memcpy(c->fan, F->ring, m * sizeof *c->fan);
    for (size_t e = m; e < m + 8; e++) c->fan[e] = i;
    if (!(closed && dual_cell(B, g, c->fan, m, &a, box))) {
        B->neb = 0;
        CVT_TRY(ring_cut(B, g, m, &a, &b));
        octagon_of(&a, &o);
        danger_box(&o, 4 * tol, box);
        B->oct_ok = 1;
    }

    /* the certificate (the octagon of a dual polygon is made when a
     * candidate needs it) */
    const grid *gr = &B->gr;
    size_t bx0 = bucket_x(gr, gx + box[0]), bx1 = bucket_x(gr, gx + box[1]);
    size_t by0 = bucket_y(gr, gy + box[2]), by1 = bucket_y(gr, gy + box[3]);
    size_t scan = 0;
    for (size_t y = by0; y <= by1; y++)
        scan += gr->start[y * gr->nx + bx1 + 1] - gr->start[y * gr->nx + bx0];
    if (scan > GRID_MAX_SCAN && scan > GRID_CROWDED * (bx1 - bx0 + 1) * (by1 - by0 + 1)) {
        /* a cluster: the box's buckets hold many more points than the box */
        CVT_TRY(flood(B, i, s, seed, m, &a, &b, &o, box));
    } else if (scan > GRID_MAX_SCAN && gr->bb) {
        CVT_TRY(scan_boxes(B, &a, &b, g, m, &o, box, bx0, bx1, by0, by1));
    } else if (scan > GRID_MAX_SCAN) {
        /* a large box (points along lines with wide gaps, whose cells are
         * long strips): its buckets, one point after the other */
        for (size_t y = by0; y <= by1 && a.n; y++) {
            size_t q1 = gr->start[y * gr->nx + bx1 + 1];
            for (size_t q = gr->start[y * gr->nx + bx0]; q < q1 && a.n; q++)
                CVT_TRY(candidate(B, &a, &b, g, q, m, &o, box));
        }
    } else {
        /* the points in the box first, without branches (about half the
         * scanned ones are, a coin toss for the predictor), then those
         * still in the box as it shrinks */
        cvt_idx cand[GRID_MAX_SCAN];
        size_t nc = 0;
        for (size_t y = by0; y <= by1; y++) {
            size_t q1 = gr->start[y * gr->nx + bx1 + 1];
            for (size_t q = gr->start[y * gr->nx + bx0]; q < q1; q++) {
                double dx = gr->xy[2 * q] - gx, dy = gr->xy[2 * q + 1] - gy;
                cand[nc] = (cvt_idx)q;
                nc += (dx >= box[0]) & (dx <= box[1]) & (dy >= box[2]) & (dy <= box[3]);
            }
        }
        for (size_t e = 0; e < nc && a.n; e++) CVT_TRY(candidate(B, &a, &b, g, cand[e], m, &o, box));
    }

done:
    CVT_ASSERT(!a.overflow);
    /* cut down to nothing within tol: a cell thinner than that, which only
     * a generator with another within about tol of it has; it is left
     * empty (what it misses of the domain is below the tolerance) */
    if (a.n < 3) a.n = 0;
    if (*cur + a.n > c->cap_v) CVT_TRY(cvt_cells_reserve_vertices(c, *cur, a.n));
    double *ox = c->vx + *cur, *oy = c->vy + *cur;
    size_t q = 0;
    for (; q + 4 <= a.n; q += 4) {
        v4d x = load4(a.x + q) + gx, y = load4(a.y + q) + gy;
        memcpy(ox + q, &x, sizeof x);
        memcpy(oy + q, &y, sizeof y);
    }
    for (; q < a.n; q++) ox[q] = a.x[q] + gx, oy[q] = a.y[q] + gy;
    *cur += a.n;
    return CVT_OK;
}

/* dst[0..m) = src[0..m), m >= 3 (a cell), as blocks of four with the last
 * one overlapping the one before (a library call costs more for a few
 * doubles); nothing outside [0, m) is read or written. */
static inline void copy_cell(double *dst, const double *src, size_t m)
{
    if (m < 4) {
        for (size_t q = 0; q < m; q++) dst[q] = src[q];
        return;
    }
    for (size_t q = 0; q + 4 < m; q += 4) {
        v4d v = load4(src + q);
        memcpy(dst + q, &v, sizeof v);
    }
    v4d v = load4(src + m - 4);
    memcpy(dst + m - 4, &v, sizeof v);
}

/* 1 when consecutive generators are near each other, as along a
 * space-filling curve (the Lloyd engine numbers them so): their mean L1
 * step is then of the order of the spacing sqrt(area / n), against a third
 * of the extent or so for a random numbering; the line is drawn at 8
 * spacings. */
static int numbered_along_curve(const double *xy, size_t n)
{
    if (n < 2) return 1;
    double xl = xy[0], xh = xy[0], yl = xy[1], yh = xy[1], step = 0;
    for (size_t i = 1; i < n; i++) {
        double x = xy[2 * i], y = xy[2 * i + 1];
        step += fabs(x - xy[2 * i - 2]) + fabs(y - xy[2 * i - 1]);
        xl = x < xl ? x : xl, xh = x > xh ? x : xh;
        yl = y < yl ? y : yl, yh = y > yh ? y : yh;
    }
    double spacing = sqrt((xh - xl) * (yh - yl) / (double)n);
    return step < 8.0 * spacing * (double)(n - 1);
}

/* The cells of dt's generators in their own order, which is taken to be
 * local (neighbours near in memory), each cell written where it belongs. */
/* The builder of dt's cells in dom: constants, the grid and the marks. */
static cvt_status builder_init(builder *B, const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                               int fill)
{
    double w = dom->xmax - dom->xmin, h = dom->ymax - dom->ymin;
    memset(B, 0, sizeof *B);
    B->dt = dt, B->dom = dom, B->c = c, B->tol = 64.0 * DBL_EPSILON * (w > h ? w : h);
    if (dom->n_loops == 1 && dom->loop_start[1] == 4) {
        B->box = 1;
        for (size_t q = 0; q < 4; q++)
            B->box &= (dom->x[q] == dom->xmin || dom->x[q] == dom->xmax) &&
                      (dom->y[q] == dom->ymin || dom->y[q] == dom->ymax);
    }
    uint32_t *count;
    CVT_TRY(build_grid(B, &count, fill));
    /* tol is 64 DBL_EPSILON times the domain's larger side */
    B->rmax = 4.0 * (B->tol / (64.0 * DBL_EPSILON));
    B->gorg = (v4d){B->gr.x0, B->gr.x0, B->gr.y0, B->gr.y0};
    B->gin = (v4d){B->gr.ix, B->gr.ix, B->gr.iy, B->gr.iy};
    B->gtop = (v4d){(double)(B->gr.nx - 1), (double)(B->gr.nx - 1), (double)(B->gr.ny - 1),
                    (double)(B->gr.ny - 1)};
    return CVT_OK;
}

cvt_status cvt_cells_linf_certified(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                                    unsigned char *good);
cvt_status cvt_cells_linf_certified(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                                    unsigned char *good)
{
    builder B;
    CVT_TRY(builder_init(&B, dt, dom, c, 1));
    memset(good, 0, dt->n_tri);
    B.cert_out = good;
    if (!certify(&B)) memset(good, 0, dt->n_tri);
    return CVT_OK;
}

/* The cells of generators [i0, i1), each at *cur of B->c's vertex arrays
 * (B's own thread's), its row's start in start[i]; *made counts them. */
static cvt_status cells_range(builder *B, size_t i0, size_t i1, cvt_idx *start, size_t *cur,
                              size_t *made)
{
    const cvt_dt *dt = B->dt;
    const size_t n = dt->n_points;
    fan F[BATCH];
    cvt_idx ids[BATCH];
    for (size_t j0 = i0; j0 < i1; j0 += BATCH) {
        size_t kb = i1 - j0 < BATCH ? i1 - j0 : BATCH;
        for (size_t q = 0; q < kb; q++) ids[q] = (cvt_idx)(j0 + q);
        walk_fans(B, ids, kb, F);
        for (size_t q = 0; q < kb; q++) {
            size_t i = j0 + q;
            if (i + 8 < n) {
                __builtin_prefetch(dt->vert_tri + i + 8);
                cvt_idx t = dt->vert_tri[i + 4];
                if (t != CVT_NONE) {
                    __builtin_prefetch(dt->tri_v + 3 * (size_t)t);
                    __builtin_prefetch(dt->tri_adj + 3 * (size_t)t);
                }
            }
            start[i] = (cvt_idx)*cur;
            if (dt->dup_of[i] != i) continue;
            CVT_TRY(cell_of(B, (cvt_idx)i, (uint32_t)(i + 1), cur, F + q));
            (*made)++;
        }
    }
    return CVT_OK;
}

/* Every triangle's state and centre in the calling thread: by the
 * certificate, or where it gives up (ties everywhere) by a scan of each
 * square not scanned yet, in triangle order (the slots were filled in
 * insertion order, so neighbours mostly are near).  The certificate costs
 * about what the scans cost on a jittered grid, 7% less a cell in Lloyd
 * runs, 10% less on random points (whose rows of varying length the
 * scans mispredict). */
static int states_serial(builder *B)
{
    if (certify(B)) return 0;
    enum { TRI_AHEAD = 8 };
    const cvt_dt *dt = B->dt;
    const size_t nt = dt->n_tri;
    for (size_t t = 0; t < nt; t++) {
        if (t + TRI_AHEAD < nt) {
            const cvt_idx *v = dt->tri_v + 3 * (t + TRI_AHEAD);
            for (int q = 0; q < 3; q++) __builtin_prefetch(dt->xy + 2 * (size_t)v[q]);
        }
        if (B->tstate[t] != TRI_CERT) continue; /* scanned already */
        tri_square(B, (cvt_idx)t);
    }
    return 1;
}

/* The threaded build (cvt_cells_set_threads).  Every phase that is made
 * piece by piece hands its pieces out in turn (cvt_pieces), and each
 * piece's result depends on the piece alone: the certificate's blocks
 * (its marks are added up, which is exact), the triangle states, the
 * renumbering's loops, the cells (cvt_pieces_shift sizes their pieces;
 * each is written by whichever thread took it into its own arrays) and
 * their join or gather.  So the cells are the same, bit for bit, on any
 * number of threads. */
enum { MIN_THREADED = 2048 };

typedef struct crew {
    cvt_cells *c;
    builder *B;              /* the shared state: grid, states, tables */
    builder *W;              /* one builder a thread (W[0]: the caller's) */
    int threads;
    size_t piece;            /* generators a piece of the cells, 2^shift */
    int shift;               /* (cvt_pieces_shift) */
    size_t room;             /* vertices a piece of cells is taken to need at most */
    /* the current phase's pieces; the cells' from both ends: thread 0
     * takes them from the front (into the output itself, when joined),
     * the others from the back */
    cvt_pieces P;
    /* the cells' pieces: who[k] made piece k, at lo[k] .. hi[k] of its
     * arrays, going to off[k] of the output */
    size_t *who, *lo, *hi, *off;
    size_t made[CVT_POOL_MAX];
    /* grid_threaded: each thread's bucket counts, then cursors; the bucket
     * of each generator; the sums over each thread's range of buckets */
    uint32_t *cnt[CVT_POOL_MAX], *bk;
    size_t gsum[CVT_POOL_MAX];
    /* the gather (generators numbered at random) */
    const cvt_idx *row, *inv;
} crew;



/* The end of piece k of the cells' n generators (it begins at k piece). */
static inline size_t piece_end(const crew *K, size_t k, size_t n)
{
    return (k + 1) * K->piece < n ? (k + 1) * K->piece : n;
}



static void job_certify(void *arg, int w)
{
    crew *K = arg;
    builder *b = &K->W[w];
    const size_t nt = b->dt->n_tri;
    if (w) certify_clear(b);
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        size_t t0 = k * CERT_BLOCK, t1 = t0 + CERT_BLOCK < nt ? t0 + CERT_BLOCK : nt;
        certify_block(b, t0, t1);
    }
}

static void job_states(void *arg, int w)
{
    crew *K = arg;
    builder *b = &K->W[w];
    const size_t nt = b->dt->n_tri;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;)
        certify_states(b, k * CERT_BLOCK, k * CERT_BLOCK + CERT_BLOCK < nt ? k * CERT_BLOCK + CERT_BLOCK : nt);
}

static void job_scan(void *arg, int w)
{
    crew *K = arg;
    builder *b = &K->W[w];
    const size_t nt = b->dt->n_tri;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        size_t t1 = k * CERT_BLOCK + CERT_BLOCK < nt ? k * CERT_BLOCK + CERT_BLOCK : nt;
        for (size_t t = k * CERT_BLOCK; t < t1; t++)
            if (b->tstate[t] == TRI_CERT) tri_square(b, (cvt_idx)t);
    }
}

static void job_cells(void *arg, int w)
{
    crew *K = arg;
    builder *b = &K->W[w];
    const size_t n = b->dt->n_points;
    cvt_status st; /* the room of b->c was made first (cvt_cells_thread_room) */
    /* counters in this thread's own variables (the crew's are on shared
     * cache lines) */
    size_t cur = 0, made = 0;
    /* a thread past the first (room for a share, cvt_cells_share_room)
     * takes no piece its room left might not hold; the caller's thread
     * makes the rest */
    for (size_t k; (w == 0 || cur + K->room <= b->c->cap_v) &&
                   (k = cvt_pieces_next_end(&K->P, w == 0)) < K->P.count;) {
        size_t i0 = k * K->piece, i1 = piece_end(K, k, n);
        K->who[k] = (size_t)w, K->lo[k] = cur;
        st = cells_range(b, i0, i1, K->c->start, &cur, &made);
        K->hi[k] = cur;
        if (st != CVT_OK) {
            cvt_pieces_fail(&K->P, st);
            return;
        }
    }
    K->made[w] = made;
}

/* Piece k of the cells copied to its place in the output, its rows
 * moved with it. */
static void job_join(void *arg, int w)
{
    (void)w;
    crew *K = arg;
    cvt_cells *c = K->c;
    const size_t n = K->W[0].dt->n_points;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        if (K->who[k] == 0) continue; /* made in place */
        const cvt_cells *from = &c->work[K->who[k]];
        const size_t lo = K->lo[k], m = K->hi[k] - lo, off = K->off[k];
        memcpy(c->vx + off, from->vx + lo, m * sizeof *c->vx);
        memcpy(c->vy + off, from->vy + lo, m * sizeof *c->vy);
        size_t i1 = piece_end(K, k, n);
        for (size_t i = k * K->piece; i < i1; i++) c->start[i] = (cvt_idx)(c->start[i] - lo + off);
    }
}

/* The grid of build_grid filled on the crew's threads, the same numbers:
 * each thread counts its own range of generators into counts of its own;
 * the bucket starts and each thread's cursors come from those, by ranges
 * of buckets (a thread's points go after those of the threads before it in
 * each bucket, so a bucket lists its points in generator order, as in
 * build_grid); then each thread places its range. */
static inline size_t part_of(size_t n, int w, int k) { return (size_t)w * n / (size_t)k; }

static void job_grid_count(void *arg, int w)
{
    crew *K = arg;
    const builder *B = K->B;
    const grid *gr = &B->gr;
    const cvt_dt *dt = B->dt;
    const size_t n = dt->n_points, nbk = gr->nx * gr->ny;
    uint32_t *cnt = K->cnt[w];
    memset(cnt, 0, nbk * sizeof *cnt);
    for (size_t i = part_of(n, w, K->threads), i1 = part_of(n, w + 1, K->threads); i < i1; i++) {
        if (dt->dup_of[i] != i) continue;
        size_t bx = bucket_x(gr, dt->xy[2 * i]), by = bucket_y(gr, dt->xy[2 * i + 1]);
        size_t b = by * gr->nx + bx;
        K->bk[i] = (uint32_t)b;
        B->vcell[i] = (uint32_t)((by >> CERT_SHIFT) * B->cnx + (bx >> CERT_SHIFT));
        cnt[b]++;
    }
}

static void job_grid_sum(void *arg, int w)
{
    crew *K = arg;
    const size_t nbk = K->B->gr.nx * K->B->gr.ny;
    size_t sum = 0;
    for (size_t b = part_of(nbk, w, K->threads), b1 = part_of(nbk, w + 1, K->threads); b < b1; b++)
        for (int v = 0; v < K->threads; v++) sum += K->cnt[v][b];
    K->gsum[w] = sum;
}

static void job_grid_cursors(void *arg, int w)
{
    crew *K = arg;
    cvt_idx *st = (cvt_idx *)K->B->gr.start; /* the grid's own, in c->cc */
    const size_t nbk = K->B->gr.nx * K->B->gr.ny;
    size_t run = K->gsum[w];
    for (size_t b = part_of(nbk, w, K->threads), b1 = part_of(nbk, w + 1, K->threads); b < b1; b++) {
        st[b] = (cvt_idx)run;
        for (int v = 0; v < K->threads; v++) {
            uint32_t m = K->cnt[v][b];
            K->cnt[v][b] = (uint32_t)run, run += m;
        }
    }
}

static void job_grid_place(void *arg, int w)
{
    crew *K = arg;
    const builder *B = K->B;
    const grid *gr = &B->gr;
    const cvt_dt *dt = B->dt;
    const size_t n = dt->n_points;
    uint32_t *cur = K->cnt[w];
    double *pts = (double *)gr->xy; /* the grid's own arrays, in c->cc */
    cvt_idx *id = (cvt_idx *)gr->id;
    for (size_t i = part_of(n, w, K->threads), i1 = part_of(n, w + 1, K->threads); i < i1; i++) {
        if (dt->dup_of[i] != i) continue;
        size_t q = cur[K->bk[i]]++;
        pts[2 * q] = dt->xy[2 * i], pts[2 * q + 1] = dt->xy[2 * i + 1];
        id[q] = (cvt_idx)i;
    }
}

static cvt_status grid_threaded(builder *B, crew *K)
{
    cvt_cells *c = B->c;
    const size_t n = B->dt->n_points, nbk = B->gr.nx * B->gr.ny;
    for (int w = 0; w < K->threads; w++) {
        cvt_cells *own = &c->work[w];
        if (nbk > own->cap_ts)
            CVT_TRY(cvt_grow(own->alloc, (void **)&own->tstart, &own->cap_ts, nbk, sizeof(cvt_idx)));
        K->cnt[w] = own->tstart;
    }
    /* the bucket numbers go where build_grid keeps them (count[], the n
     * words after the ids) */
    K->B = B, K->bk = (uint32_t *)B->gr.id + n;
    cvt_pool_run(c->pool, job_grid_count, K);
    cvt_pool_run(c->pool, job_grid_sum, K);
    size_t run = 0;
    for (int w = 0; w < K->threads; w++) {
        size_t m = K->gsum[w];
        K->gsum[w] = run, run += m;
    }
    ((cvt_idx *)B->gr.start)[nbk] = (cvt_idx)run;
    cvt_pool_run(c->pool, job_grid_cursors, K);
    cvt_pool_run(c->pool, job_grid_place, K);
    return CVT_OK;
}

/* The cells of B's triangulation on c's threads, every triangle's state
 * first; left in the threads' arrays (the pieces of K) when join is 0,
 * else joined in c's own, in generator order. */
static cvt_status build_threaded(builder *B, crew *K, int join)
{
    const cvt_dt *dt = B->dt;
    cvt_cells *c = B->c;
    const size_t n = dt->n_points, nt = dt->n_tri;
    const size_t nbt = (B->cnx + 1) * (B->cny + 1), nbf = (B->gr.nx + 1) * (B->gr.ny + 1);
    /* the certificate: thread 0 marks on B's tables, the others on their
     * own (in their tstart), added up after */
    certify_clear(B);
    for (int w = 0; w < K->threads; w++) {
        K->W[w] = *B;
        if (!w) continue;
        cvt_cells *own = &c->work[w];
        K->W[w].c = own;
        if (nbt + nbf > own->cap_ts)
            CVT_TRY(cvt_grow(own->alloc, (void **)&own->tstart, &own->cap_ts, nbt + nbf, sizeof(cvt_idx)));
        K->W[w].fdiff = (int32_t *)(void *)own->tstart, K->W[w].gdiff = K->W[w].fdiff + nbt;
    }
    const size_t blocks = (nt + CERT_BLOCK - 1) / CERT_BLOCK;
    CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, blocks, job_certify, K));
    B->nfail = K->W[0].nfail;
    for (int w = 1; w < K->threads; w++) {
        const int32_t *f = K->W[w].fdiff, *g = K->W[w].gdiff;
        for (size_t q = 0; q < nbt; q++) B->fdiff[q] += f[q];
        for (size_t q = 0; q < nbf; q++) B->gdiff[q] += g[q];
        B->nfail += K->W[w].nfail;
    }
    if (certify_gives_up(B)) {
        CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, blocks, job_scan, K));
        CVT_TRY(grid_boxes(B)); /* as in build_in_order */
    } else {
        if (B->nfail) certify_tables(B);
        for (int w = 0; w < K->threads; w++) K->W[w].nfail = B->nfail;
        CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, blocks, job_states, K));
    }
    /* the cells, piece by piece; thread 0 too into arrays of its own, its
     * marks B's (cleared by build_grid), the others' made when a flood
     * first needs them */
    const size_t pieces = (n + K->piece - 1) / K->piece;
    if (4 * pieces > c->cap_parts) CVT_TRY(CVT_GROW(c->alloc, c->parts, c->cap_parts, 4 * pieces));
    K->who = c->parts, K->lo = K->who + pieces, K->hi = K->lo + pieces, K->off = K->hi + pieces;
    const size_t marks = n + 1 + nt;
    for (int w = 0; w < K->threads; w++) {
        cvt_cells *own = w || !join ? &c->work[w] : c;
        K->W[w].c = own;
        K->W[w].marks_ready = 0;
        K->W[w].gr.bb = B->gr.bb, K->W[w].gr.cb = B->gr.cb;
        if (!w) {
            CVT_TRY(cvt_cells_thread_room(c, own, 16 * n + 64));
            continue;
        }
        CVT_TRY(cvt_cells_share_room(c, own, 16 * n + 64, K->room));
        /* a thread past the first has marks of its own (cleared when a
         * flood first needs them), made here whether it floods or not */
        if ((marks + 1) / 2 > own->cap_cc)
            CVT_TRY(cvt_grow(own->alloc, (void **)&own->cc, &own->cap_cc, (marks + 1) / 2, sizeof(double)));
        K->W[w].vmark = (uint32_t *)(void *)own->cc, K->W[w].tmark = K->W[w].vmark + n + 1;
    }
    CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_cells, K));
    CVT_TRY(cvt_cells_even_scratch(c));
    c->n_clipped = 0;
    for (int w = 0; w < K->threads; w++) c->n_clipped += K->made[w];
    size_t total = 0;
    for (size_t k = 0; k < pieces; k++) K->off[k] = total, total += K->hi[k] - K->lo[k];
    K->P.count = pieces;
    if (!join) return CVT_OK;
    /* thread 0's pieces, from the front, are in place already (and kept
     * when the output grows) */
    CVT_TRY(cvt_cells_output_room(c, total + 8, 16 * n + 64));
    CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_join, K));
    c->start[n] = (cvt_idx)total;
    return CVT_OK;
}

/* The cells of dt in generator order, which is taken to be local
 * (neighbours near in memory), each cell written where it belongs; on
 * c's threads when it has more than one (and there are enough cells),
 * then left in their pieces (K) unless join. */
static cvt_status build_in_order(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c, crew *K,
                                 int join)
{
    size_t n = dt->n_points;
    builder B;
    CVT_TRY(builder_init(&B, dt, dom, c, K == NULL));
    if (K) {
        CVT_TRY(grid_threaded(&B, K));
        return build_threaded(&B, K, join);
    }
    CVT_TRY(cvt_cells_reserve_vertices(c, 0, 16 * n + 64));
    /* ties everywhere (the certificate gave up): large boxes come, and
     * scan_boxes wants the grid's boxes */
    if (states_serial(&B)) CVT_TRY(grid_boxes(&B));
    size_t cur = 0, made = 0;
    CVT_TRY(cells_range(&B, 0, n, c->start, &cur, &made));
    c->start[n] = (cvt_idx)cur;
    c->n_clipped = made;
    return CVT_OK;
}

/* renumber's arrays, and its loops over [lo, hi): each writes what the
 * others do not read until the next loop, so a loop may be split among
 * threads at any points. */
typedef struct renumbering {
    const cvt_dt *dt;
    size_t n, nq;
    cvt_idx *iv, *ord, *dup, *vt, *tv;
    double *xy;
} renumbering;

enum { RENUMBER_AHEAD = 16, RENUMBER_PIECE = 1 << 15 };

/* the new numbers */
static void renumber_numbers(const renumbering *R, size_t lo, size_t hi)
{
    const cvt_idx *order = R->dt->order;
    for (size_t k = lo; k < hi; k++) {
        if (k + RENUMBER_AHEAD < hi) __builtin_prefetch(R->iv + order[k + RENUMBER_AHEAD], 1);
        R->iv[order[k]] = (cvt_idx)k, R->ord[k] = (cvt_idx)k;
    }
}

/* the generators' data, read in their own order and written to their new
 * places (random writes, asked for ahead, cost less here than random
 * reads) */
static void renumber_points(const renumbering *R, size_t lo, size_t hi)
{
    const cvt_dt *dt = R->dt;
    for (size_t i = lo; i < hi; i++) {
        if (i + RENUMBER_AHEAD < hi) {
            size_t f = R->iv[i + RENUMBER_AHEAD];
            __builtin_prefetch(R->xy + 2 * f, 1);
            __builtin_prefetch(R->vt + f, 1);
            __builtin_prefetch(R->dup + f, 1);
        }
        size_t k = R->iv[i];
        R->xy[2 * k] = dt->xy[2 * i], R->xy[2 * k + 1] = dt->xy[2 * i + 1];
        R->vt[k] = dt->vert_tri[i], R->dup[k] = dt->dup_of[i];
    }
}

/* a duplicate's partner (rare), once every number is known */
static void renumber_dups(const renumbering *R, size_t lo, size_t hi)
{
    const cvt_idx *order = R->dt->order;
    for (size_t k = lo; k < hi; k++)
        if (R->dup[k] != order[k]) R->dup[k] = R->iv[R->dup[k]];
        else R->dup[k] = (cvt_idx)k;
}

/* the triangles' vertices (lo, hi count words of their array): the
 * infinite vertex keeps its number (n), and so does anything that is not
 * a generator's */
static void renumber_triangles(const renumbering *R, size_t lo, size_t hi)
{
    const cvt_idx *src = R->dt->tri_v;
    const size_t n = R->n;
    for (size_t q = lo; q < hi; q++) {
        if (q + 2 * RENUMBER_AHEAD < hi && src[q + 2 * RENUMBER_AHEAD] < n)
            __builtin_prefetch(R->iv + src[q + 2 * RENUMBER_AHEAD]);
        cvt_idx v = src[q];
        R->tv[q] = v < n ? R->iv[v] : v;
    }
}

/* One of renumber's loops on the crew's threads, by pieces. */
typedef struct renumber_job {
    crew *K;
    const renumbering *R;
    void (*loop)(const renumbering *, size_t, size_t);
    size_t total;
} renumber_job;

static void job_renumber(void *arg, int w)
{
    (void)w;
    const renumber_job *J = arg;
    for (size_t k; (k = cvt_pieces_next(&J->K->P)) < J->K->P.count;) {
        size_t lo = k * RENUMBER_PIECE, hi = lo + RENUMBER_PIECE < J->total ? lo + RENUMBER_PIECE : J->total;
        J->loop(J->R, lo, hi);
    }
}

static void renumber_loop(crew *K, const renumbering *R,
                          void (*loop)(const renumbering *, size_t, size_t), size_t total)
{
    if (!K) {
        loop(R, 0, total);
        return;
    }
    renumber_job J = {K, R, loop, total};
    /* nothing fails in these loops */
    (void)cvt_pool_run_pieces(K->c->pool, &K->P, (total + RENUMBER_PIECE - 1) / RENUMBER_PIECE,
                              job_renumber, &J);
}

/* dt renumbered in its insertion order (each round follows a Hilbert
 * curve), into *S: coordinates, triangles' vertices, first triangles,
 * duplicates, and an order that is the identity; the triangles keep their
 * slots and their vertices' places, so every cell is made from the same
 * numbers as in dt (bit for bit the same).  The arrays live in the L2
 * path's scratch, c->tvx (coordinates) and c->tstart (words: inv, the
 * new number of each generator; order, n + 1 with room for the rows
 * after the build; duplicates; first triangles; vertices).  On the crew's
 * threads when K is not NULL. */
static cvt_status renumber(const cvt_dt *dt, cvt_cells *c, crew *K, cvt_dt *S, cvt_idx **inv)
{
    const size_t n = dt->n_points, nq = 3 * (dt->n_tri + dt->n_ghost);
    const size_t words = n + (n + 1) + n + (n + 1) + nq;
    if (2 * n > c->cap_t) {
        size_t c1 = c->cap_t, c2 = c->cap_t;
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->tvx, &c1, 2 * n, sizeof(double)));
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->tvy, &c2, 2 * n, sizeof(double)));
        c->cap_t = c1 < c2 ? c1 : c2;
    }
    if (words > c->cap_ts)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->tstart, &c->cap_ts, words, sizeof(cvt_idx)));
    renumbering R = {dt, n, nq, NULL, NULL, NULL, NULL, NULL, c->tvx};
    R.iv = c->tstart, R.ord = R.iv + n, R.dup = R.ord + n + 1, R.vt = R.dup + n, R.tv = R.vt + n + 1;
    renumber_loop(K, &R, renumber_numbers, n);
    renumber_loop(K, &R, renumber_points, n);
    R.vt[n] = dt->vert_tri[n];
    renumber_loop(K, &R, renumber_dups, n);
    renumber_loop(K, &R, renumber_triangles, nq);
    *S = *dt;
    S->xy = R.xy, S->tri_v = R.tv, S->vert_tri = R.vt, S->dup_of = R.dup, S->order = R.ord;
    *inv = R.iv;
    return CVT_OK;
}

/* The gather on threads (the cells left in their pieces by
 * build_threaded, of the renumbered generators): each generator's row
 * length first, then (after the prefix sums) its cell copied, both by
 * pieces of generators. */
static size_t made_length(const crew *K, size_t n, size_t j)
{
    size_t to = (j + 1) & (K->piece - 1) && j + 1 < n ? K->row[j + 1] : K->hi[j >> K->shift];
    return to - K->row[j];
}

static void job_lengths(void *arg, int w)
{
    (void)w;
    crew *K = arg;
    cvt_cells *c = K->c;
    const size_t n = K->W[0].dt->n_points;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        size_t i1 = piece_end(K, k, n);
        for (size_t i = k * K->piece; i < i1; i++) {
            if (i + 32 < i1) __builtin_prefetch(K->row + K->inv[i + 32]);
            c->start[i] = (cvt_idx)made_length(K, n, K->inv[i]);
        }
    }
}

static void job_gather(void *arg, int w)
{
    (void)w;
    crew *K = arg;
    cvt_cells *c = K->c;
    const size_t n = K->W[0].dt->n_points;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        size_t i1 = piece_end(K, k, n);
        for (size_t i = k * K->piece; i < i1; i++) {
            if (i + 32 < i1) __builtin_prefetch(K->row + K->inv[i + 32]);
            if (i + 16 < i1) {
                size_t j = K->inv[i + 16];
                const cvt_cells *f = &c->work[K->who[j >> K->shift]];
                __builtin_prefetch(f->vx + K->row[j]);
                __builtin_prefetch(f->vy + K->row[j]);
            }
            size_t j = K->inv[i], pos = c->start[i], m = c->start[i + 1] - pos;
            if (!m) continue;
            const cvt_cells *f = &c->work[K->who[j >> K->shift]];
            copy_cell(c->vx + pos, f->vx + K->row[j], m);
            copy_cell(c->vy + pos, f->vy + K->row[j], m);
        }
    }
}

cvt_status cvt_cells_build_linf(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c)
{
    size_t n = dt->n_points;
    /* threads: a builder each, in c's memory (not on the caller's stack,
     * which may be small), each on cache lines of its own */
    crew crew0, *K = NULL;
    if (c->threads > 1 && c->pool && n >= MIN_THREADED) {
        const size_t need = (size_t)c->threads * sizeof(builder) + 64;
        if (need > c->cap_crew_mem)
            CVT_TRY(cvt_grow(c->alloc, (void **)&c->crew_mem, &c->cap_crew_mem, need, 1));
        builder *W = (builder *)(void *)(((uintptr_t)c->crew_mem + 63) & ~(uintptr_t)63);
        memset(&crew0, 0, sizeof crew0);
        crew0.c = c, crew0.W = W, crew0.threads = c->threads, crew0.shift = cvt_pieces_shift(n);
        crew0.piece = (size_t)1 << crew0.shift;
        /* about 14 vertices a cell; a piece that needs more than this
         * grows its thread's arrays */
        crew0.room = 24 * crew0.piece + 64;
        K = &crew0;
    }
    if (numbered_along_curve(dt->xy, n)) return build_in_order(dt, dom, c, K, 1);
    /* generators numbered any other way: walking them in their own order
     * would jump across the triangulation at every cell, so the cells are
     * made for the triangulation renumbered in insertion order (every
     * array they read is then local)... */
    cvt_dt S;
    cvt_idx *inv;
    CVT_TRY(renumber(dt, c, K, &S, &inv));
    CVT_TRY(build_in_order(&S, dom, c, K, 0));
    /* ...then moved into generator order in the scratch arrays, which
     * become the output (the two pairs of buffers swap roles): the rows
     * kept first (in S's order array, n + 1 words), then the cells gathered
     * by generator, read where they were made and written one after the
     * other (random reads, asked for ahead, cost less than random writes) */
    cvt_idx *row = S.order;
    memcpy(row, c->start, (n + 1) * sizeof *row);
    if (K) {
        /* on threads, from the pieces straight into the output */
        K->row = row, K->inv = inv;
        const size_t pieces = K->P.count;
        CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_lengths, K));
        size_t pos = 0;
        for (size_t i = 0; i < n; i++) {
            size_t m = c->start[i];
            c->start[i] = (cvt_idx)pos, pos += m;
        }
        c->start[n] = (cvt_idx)pos;
        CVT_TRY(cvt_cells_output_room(c, pos + 8, 16 * n + 64));
        return cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_gather, K);
    }
    size_t cur = row[n];
    if (cur + 8 > c->cap_s / 2) {
        size_t c1 = c->cap_s, c2 = c->cap_s;
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->sx, &c1, 2 * (cur + 8), sizeof(double)));
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->sy, &c2, 2 * (cur + 8), sizeof(double)));
        c->cap_s = c1 < c2 ? c1 : c2;
    }
    size_t pos = 0;
    for (size_t i = 0; i < n; i++) {
        if (i + 32 < n) __builtin_prefetch(row + inv[i + 32]);
        if (i + 16 < n) {
            size_t f = row[inv[i + 16]];
            __builtin_prefetch(c->vx + f);
            __builtin_prefetch(c->vy + f);
        }
        size_t k = inv[i];
        size_t from = row[k], m = row[k + 1] - from;
        c->start[i] = (cvt_idx)pos;
        if (!m) continue;
        copy_cell(c->sx + pos, c->vx + from, m);
        copy_cell(c->sy + pos, c->vy + from, m);
        pos += m;
    }
    c->start[n] = (cvt_idx)pos;
    double *tmp = c->vx;
    c->vx = c->sx, c->sx = tmp;
    tmp = c->vy, c->vy = c->sy, c->sy = tmp;
    size_t cv = c->cap_v;
    c->cap_v = c->cap_s, c->cap_s = cv;
    return CVT_OK;
}
