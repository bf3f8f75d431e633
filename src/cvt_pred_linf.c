/* cvt_pred_linf: the L-infinity conflict test of the Bowyer-Watson insertion
 * (cvt_insquare), the exact comparison of coordinate differences it is built
 * from (cvt_cmp_diff), and the circumsquare itself (cvt_linf_circumsquare),
 * the L-infinity Voronoi vertex of a triangle, for the cell code.
 *
 * Notation: T = (a, b, c) counter-clockwise, B = [xmin, xmax] x [ymin, ymax]
 * its bounding box, W = xmax - xmin, H = ymax - ymin.  A circumsquare is a
 * closed axis-aligned square with a, b and c on its boundary.  Below W >= H;
 * the case H > W is the same with x and y exchanged.
 *
 * 1. Which circumsquares exist.  A circumsquare contains B, so its side is
 *    at least W, and a point on its left side is a leftmost point: each side
 *    lies on a side line of B.  A square of side W spans exactly [xmin, xmax],
 *    so points with x = xmin or x = xmax are on it; a point strictly between
 *    (the "x-middle" point m; three points have at most one) must be on the
 *    top or the bottom side, which needs my = ymax or my = ymin.  Hence:
 *
 *    (U) unique.  m exists, my = ymax: the square [xmin, xmax] x [ymax - W,
 *        ymax]; my = ymin: [xmin, xmax] x [ymin, ymin + W].  With W = H this
 *        is B itself.
 *               a-------m--+          m on the top side of B; the square
 *               |          |          hangs down from it by W, below B.
 *               |       c  |
 *               +----------+  <- ymax - W
 *    (S) sliding.  No x-middle point (two points share x = xmin or x = xmax)
 *        and W > H: every [xmin, xmax] x [t - W, t], ymax <= t <= ymin + W,
 *        is a circumsquare.  The rectangle common to all of them is B.
 *               +..........+          (. . .) one square of the family;
 *               a          :          the common rectangle is B.
 *               |----------c
 *               b__________|
 *               +..........+
 *    (N) none.  m strictly inside B.  Then the other two points sit at
 *        opposite corners of B: a monotone staircase.  No square of side W
 *        passes through m, and a larger square (side > W >= H) touches at
 *        most one vertical and one horizontal side line of B, which m is not
 *        on: no circumsquare at all.
 *                         c           a, c at opposite corners of B,
 *                  b                  b strictly inside.
 *               a
 *    Larger squares exist in (U) and (S) when two points share a side line
 *    (then a square may grow away from that corner), but they all contain
 *    the side-W ones, so "the smallest wins" always means side max(W, H).
 *    Two points sharing a coordinate give (S) or (U), never (N).
 *
 * 2. The conflict region R.  (U): the square.  (S): B, the rectangle common
 *    to all sliding squares (the source's rule).  (N): B as well.  Why B for
 *    (N): the edge between the two corner points is never an L-infinity
 *    Delaunay edge (every square through both contains B, hence the middle
 *    point, in its interior), so T is a filler triangle of the kind that
 *    appears in hull pockets.  B is what every square through the two corner
 *    points has in common, it is the common part of the two circumsquares
 *    the triple gets when m is pushed onto the top or the bottom of B, it is
 *    the region (S) uses, and it is local: a point far away never reaches
 *    back into a filler triangle, so cavities stay near the new point (a
 *    half-plane rule would pull distant triangles into the cavity).
 *    In every case R contains B, hence T: a point strictly inside T is
 *    strictly inside R and conflicts; points of T on the boundary of R are
 *    handled by tie rule (a) below.
 *
 * 3. Ties, d on the boundary of R (never 0, decided by index):
 *    (a) d in the closed triangle (on an edge of T lying along the boundary
 *        of R, necessarily axis-parallel, or equal to a vertex): +1, so that
 *        the insertion can always take the triangle holding d.
 *    (b) (U) and (S): a, b, c lie on the boundary of R in counter-clockwise
 *        order and cut it into three arcs.  d lies inside the arc from u to
 *        w, v being the third vertex, and so strictly beyond the edge uw.
 *        Conflict iff min(id_d, id_v) < min(id_u, id_w): the insertion
 *        replaces edge uw by dv exactly when the new edge carries the lowest
 *        index of the four.  This is what the lifting perturbation of the L2
 *        test gives four cocircular points: of the two diagonals of four
 *        points on one square's boundary, the one through the lowest index
 *        passes the test from both sides, whatever the insertion order, so
 *        grid cells triangulate the same way every time.
 *                   v-------+          d on the arc u -> w (not through v):
 *                   |       d          conflict iff min(d, v) < min(u, w).
 *                   |       |
 *                   u-------w
 *    (c) (N): conflict iff min(id_d, id_m) < the indices of both corners.
 *    The answer depends only on coordinates and indices, is the same for the
 *    three cyclic shifts of (a, b, c), and commutes with quarter-turns and
 *    mirror images of the plane (see tests/test_pred_linf.c).
 *
 * 4. Exactness.  Every decision on R is a comparison of two coordinates or
 *    the sign of (p - q) - (r - s) for four coordinates: W against H is
 *    cvt_cmp_diff(xmax, xmin, ymax, ymin), d against the side y = ymax - W is
 *    cvt_cmp_diff(dy, ymax, xmin, xmax).  The tie rules find the triangle
 *    and the arc holding d by exact orientations (cvt_orient2d): d beyond
 *    the edge uw is d on the arc from u to w (see tie_break).  Nothing is
 *    rounded.
 *
 * 5. The circumsquare centre (the L-infinity Voronoi vertex), W >= H:
 *        half = W / 2,  cx = (xmin + xmax) / 2,
 *        cy = ymax - half (U, m on top),  ymin + half (U, m on the bottom),
 *        cy = (ymin + ymax) / 2 (S: the middle of the segment of centres
 *              x = cx, ymax - half <= y <= ymin + half; W = H: all agree).
 *    For H > W exchange x and y.  This centre is geometry for output and
 *    integration, never to decide topology again.
 *
 * 6. The construction's test (cvt_insquare_build).  Insertion (the
 *    Bowyer-Watson cavities of cvt_dt.c) uses a variant of the test above;
 *    the flip passes after it and every check keep cvt_insquare.  The cells
 *    (cvt_cells_linf.c) compare distances in L-infinity first and in L2 to
 *    break ties, and where a triple has several circumsquares the variant
 *    tests the one centred at the vertex of that diagram, S, instead of R:
 *    (S) sliding, W > H.  The pair p, q sharing an end line x = xe are at
 *        the same L-infinity distance (their horizontal one) from every
 *        centre of the family, so L2 splits them along y = (py + qy) / 2,
 *        and the vertex is the centre at that height, clamped to the
 *        segment of centres [ymax - W/2, ymin + W/2]:
 *        S = [xmin, xmax] x [m - W/2, m + W/2],  m = (py + qy) / 2, or the
 *            lowest or the highest square of the family where m is clamped.
 *               +..........+ <- m + W/2
 *               p          :
 *               |----------r          B, and S grown around the middle
 *               q__________|          of p and q
 *               +..........+ <- m - W/2
 *    (U) with the middle point m on a side line that another point e
 *        shares (m on the top, e at a top corner; f the third point): the
 *        larger squares hanging from that line are circumsquares too, and
 *        L2 splits m and e at mu = (mx + ex) / 2, so S has its top side on
 *        y = ymax, spans [mu - r, mu + r] with f on its far side, r =
 *        |fx - mu|, and reaches down to ymax - 2r.  (Equal extents: the
 *        same, along whichever axis has such a middle point.)
 *    Other triples: S = R.  S contains R, so every point that conflicts
 *    under section 2 conflicts here too.  Why: with R = B, a strip between
 *    two lines full of points is all ties (every point of the lines is on
 *    the boundary of every B), the index rule decides them, and insertion
 *    leaves fans of one point over long runs of the other line, whose
 *    squares reach over the next points of the lines (no flip undoes a fan:
 *    three of its four points are on one line).  With S the strip triangles
 *    conflict with the nearby points of the lines as the cells' diagram
 *    says.  Ties, d on the boundary of S: d on one side of S (not a corner)
 *    that holds exactly one vertex t (not at a corner) conflicts iff it is
 *    strictly nearer than t to the middle of that side (the cells' L2
 *    tie-break; d cannot be in the closed triangle there); otherwise, and
 *    where d is as near as t, rules (a) and (b) of section 3 with S for R
 *    (a, b and c lie on the boundary of S).  Exact: each side of S is twice
 *    a sum of input coordinates, and d is compared with it as the sign of
 *    a sum of at most 24 doubles (sum_sign), e.g. dy > m - W/2 iff
 *    2 dy - py - qy + xmax - xmin > 0.
 *
 * The file must be compiled without floating-point contraction and with
 * IEEE double evaluation (SSE2 on x86-64), as the rest of cvt_pred.
 */
#include <math.h>

#include "cvt_pred.h"

/* Error of the rounded sum s = u + v, exactly (Fast2Sum after ordering by
 * magnitude).  s must be finite; then no step overflows, because each
 * intermediate is exactly representable. */
static double sum_err(double u, double v, double s)
{
    if (fabs(u) >= fabs(v)) return v - (s - u);
    return u - (s - v);
}

/* The rare part of cvt_cmp_diff: the rounded differences x = a - b and
 * c - d are equal. */
static __attribute__((noinline)) int cmp_diff_equal(double a, double b,
                                                    double c, double d,
                                                    double x)
{
    if (isinf(x)) {
        /* Both differences overflowed the same way: |a - b| >= 2^1024 -
         * 2^970 with |a|, |b| <= DBL_MAX forces |a|, |b| >= 2^970, and the
         * same for c, d, so halving is exact and no longer overflows. */
        a *= 0.5, b *= 0.5, c *= 0.5, d *= 0.5;
        x = a - b;
        double y = c - d;
        if (x != y) return (x > y) - (x < y);
    }
    /* The exact difference is (a - b - x) - (c - d - x), and both rounding
     * errors are doubles, so one comparison settles it. */
    double ex = sum_err(a, -b, x), ey = sum_err(c, -d, x);
    return (ex > ey) - (ex < ey);
}

static inline int cmp_diff(double a, double b, double c, double d)
{
    double x = a - b, y = c - d;
    /* Rounding is monotone, so unequal rounded differences order the exact
     * ones the same way (this holds through overflow to infinity, too). */
    if (x > y) return 1;
    if (x < y) return -1;
    return cmp_diff_equal(a, b, c, d, x);
}

int cvt_cmp_diff(double a, double b, double c, double d)
{
    return cmp_diff(a, b, c, d);
}

/* One side line of the conflict region: coordinate base + (p - q), exact.
 * Plain sides have p = q = 0.  (The circumsquare reads which sides are
 * offset; the tests themselves compare coordinates directly, see
 * strict_test.) */
typedef struct side {
    double base, p, q;
    int off;
} side;

enum { KIND_NONE = 0, KIND_UNIQUE = 1, KIND_SLIDE = 2 };

typedef struct region {
    side x0, x1, y0, y1; /* R = [x0, x1] x [y0, y1] */
    double xmin, xmax, ymin, ymax; /* B */
    int kind;
    int mid;  /* KIND_NONE: the vertex strictly inside B */
    int wide; /* W >= H */
} region;

static inline side plain(double v)
{
    side s = {v, 0.0, 0.0, 0};
    return s;
}

static inline side offset(double base, double p, double q)
{
    side s = {base, p, q, 1};
    return s;
}

static inline double min3(double a, double b, double c)
{
    double m = a < b ? a : b;
    return m < c ? m : c;
}

static inline double max3(double a, double b, double c)
{
    double m = a > b ? a : b;
    return m > c ? m : c;
}

static inline void bbox(const double *const P[3], region *r)
{
    r->xmin = min3(P[0][0], P[1][0], P[2][0]);
    r->xmax = max3(P[0][0], P[1][0], P[2][0]);
    r->ymin = min3(P[0][1], P[1][1], P[2][1]);
    r->ymax = max3(P[0][1], P[1][1], P[2][1]);
}

/* Classifies the triple (section 1) and fills its conflict region; r holds
 * the bounding box already. */
static void classify(const double *const P[3], region *r)
{
    double xmin = r->xmin, xmax = r->xmax, ymin = r->ymin, ymax = r->ymax;
    r->x0 = plain(xmin);
    r->x1 = plain(xmax);
    r->y0 = plain(ymin);
    r->y1 = plain(ymax);
    r->mid = -1;
    int s = cmp_diff(xmax, xmin, ymax, ymin); /* sign(W - H) */
    r->wide = s >= 0;
    /* u: the coordinate along the long side, w: across it */
    int u = s >= 0 ? 0 : 1, w = 1 - u;
    double umin = u ? ymin : xmin, umax = u ? ymax : xmax;
    double wmin = w ? ymin : xmin, wmax = w ? ymax : xmax;
    int m = -1;
    for (int i = 0; i < 3; i++)
        if (P[i][u] > umin && P[i][u] < umax) m = i;
    if (m < 0) {
        /* every point on one of the two end lines: B itself when W = H */
        r->kind = s == 0 ? KIND_UNIQUE : KIND_SLIDE;
        return;
    }
    r->kind = KIND_UNIQUE;
    side *lo = w ? &r->y0 : &r->x0, *hi = w ? &r->y1 : &r->x1;
    if (P[m][w] == wmax) {
        if (s != 0) *lo = offset(wmax, umin, umax); /* wmax - (umax - umin) */
    } else if (P[m][w] == wmin) {
        if (s != 0) *hi = offset(wmin, umax, umin); /* wmin + (umax - umin) */
    } else {
        r->kind = KIND_NONE;
        r->mid = m;
    }
}

static inline cvt_idx min2(cvt_idx a, cvt_idx b) { return a < b ? a : b; }

static inline int sgn(double x) { return (x > 0.0) - (x < 0.0); }

/* cvt_orient2d, exact.  Where its filter cannot decide and one of the two
 * products of the determinant (ax - cx)(by - cy) - (ay - cy)(bx - cx) is
 * exactly zero (two of the points share a coordinate: on points on lines,
 * most of the ties' orientations, which the expansion took a twentieth of
 * the insertion for), the sign is that of the other product, the product
 * of the signs of two differences; a difference of two doubles rounds to
 * a number of its own sign, and to zero only when it is zero. */
static inline int orient(const double *a, const double *b, const double *c)
{
    int s = cvt_orient2d_filter(a, b, c);
    if (s) return s;
    double adx = a[0] - c[0], bdy = b[1] - c[1], ady = a[1] - c[1], bdx = b[0] - c[0];
    if (adx == 0.0 || bdy == 0.0) return -(sgn(ady) * sgn(bdx));
    if (ady == 0.0 || bdx == 0.0) return sgn(adx) * sgn(bdy);
    return cvt_orient2d_exact(a, b, c);
}

/* Section 3: d is on the boundary of R; mid is the vertex strictly inside
 * B (case (N)), or -1.  R is convex and a, b, c lie on its boundary, so the
 * chord between two of them cuts R into the triangle's side and a cap whose
 * boundary is the arc between them not through the third; d, on the
 * boundary of R and outside the closed triangle, lies strictly beyond
 * exactly one edge (beyond two, at their common vertex w, would put w
 * inside the triangle of d and the other two, so inside R), and that edge's
 * arc is the one holding d.  A point of the closed triangle on the boundary
 * of R is a vertex or on an axis-parallel edge along it: rule (a).  Exact
 * orientations decide both. */
static int tie_break(const double *const P[3], const cvt_idx I[3],
                     const double *d, cvt_idx id, int mid)
{
    int o[3]; /* o[v]: d against the edge opposite vertex v */
    for (int v = 0; v < 3; v++)
        o[v] = orient(P[(v + 1) % 3], P[(v + 2) % 3], d);
    if (o[0] >= 0 && o[1] >= 0 && o[2] >= 0) return 1; /* (a) */
    if (mid >= 0) { /* (c) */
        cvt_idx ends = min2(I[(mid + 1) % 3], I[(mid + 2) % 3]);
        return min2(id, I[mid]) < ends ? 1 : -1;
    }
    /* (b): the arc from u to w, v the vertex opposite the edge uw */
    int v = o[0] < 0 ? 0 : o[1] < 0 ? 1 : 2;
    return min2(id, I[v]) < min2(I[(v + 1) % 3], I[(v + 2) % 3]) ? 1 : -1;
}

/* The strict test, with u the axis of the longer extent L (ties between the
 * extents need no care: with equal extents every case gives B).  Returns +1
 * strictly inside R, -1 strictly outside, 0 on its boundary. */
static inline int strict_test(const double *const P[3], const double *d,
                              const double *lo, const double *hi, int u)
{
    const int w = 1 - u;
    double du = d[u], dw = d[w];
    if (du < lo[u] || du > hi[u]) return -1;
    /* is the point strictly inside the u-range (there is at most one) on
     * the top or the bottom line of B?  Flags, not branches */
    int top = 0, bot = 0;
    for (int i = 0; i < 3; i++) {
        int f = (P[i][u] > lo[u]) & (P[i][u] < hi[u]);
        top |= f & (P[i][w] == hi[w]);
        bot |= f & (P[i][w] == lo[w]);
    }
    int s0, s1; /* sign(dw - lower end), sign(dw - upper end) of R */
    if (top) {
        /* [hi_w - L, hi_w] */
        s1 = (dw > hi[w]) - (dw < hi[w]);
        if (s1 > 0) return -1;
        s0 = cmp_diff(dw, hi[w], lo[u], hi[u]);
    } else if (bot) {
        /* [lo_w, lo_w + L] */
        s0 = (dw > lo[w]) - (dw < lo[w]);
        if (s0 < 0) return -1;
        s1 = cmp_diff(dw, lo[w], hi[u], lo[u]);
    } else {
        /* sliding, staircase, or equal extents: B */
        s0 = (dw > lo[w]) - (dw < lo[w]);
        s1 = (dw > hi[w]) - (dw < hi[w]);
    }
    if (s0 < 0 || s1 > 0) return -1;
    if (s0 > 0 && s1 < 0 && du > lo[u] && du < hi[u]) return 1;
    return 0;
}

/* Section 3, d on the boundary of R: the slow path. */
static __attribute__((noinline)) int tie(const double *const P[3],
                                         const cvt_idx I[3], const double *d,
                                         cvt_idx id, const double *lo,
                                         const double *hi)
{
    /* case (N) has a vertex strictly inside B in both coordinates (the
     * middle one along the longer axis, strictly between the others along
     * the shorter one too), the other cases none */
    int mid = -1;
    for (int i = 0; i < 3; i++)
        if (P[i][0] > lo[0] && P[i][0] < hi[0] && P[i][1] > lo[1] && P[i][1] < hi[1]) mid = i;
    return tie_break(P, I, d, id, mid);
}

int cvt_insquare_strict(const double *a, const double *b, const double *c,
                        const double *d)
{
    const double *const P[3] = {a, b, c};
    double lo[2], hi[2];
    lo[0] = min3(a[0], b[0], c[0]), hi[0] = max3(a[0], b[0], c[0]);
    lo[1] = min3(a[1], b[1], c[1]), hi[1] = max3(a[1], b[1], c[1]);
    if (d[0] > lo[0] && d[0] < hi[0] && d[1] > lo[1] && d[1] < hi[1])
        return 1;
    return cmp_diff(hi[0], lo[0], hi[1], lo[1]) >= 0 ? strict_test(P, d, lo, hi, 0)
                                                     : strict_test(P, d, lo, hi, 1);
}

int cvt_insquare_exact(const double *a, const double *b, const double *c,
                       const double *d, cvt_idx ia, cvt_idx ib, cvt_idx ic,
                       cvt_idx id, cvt_pred_counts *k)
{
    int s = cvt_insquare_strict(a, b, c, d);
    if (s) return s;
    if (k) k->insquare_ties++;
    const double *const P[3] = {a, b, c};
    const cvt_idx I[3] = {ia, ib, ic};
    double lo[2], hi[2];
    lo[0] = min3(a[0], b[0], c[0]), hi[0] = max3(a[0], b[0], c[0]);
    lo[1] = min3(a[1], b[1], c[1]), hi[1] = max3(a[1], b[1], c[1]);
    return tie(P, I, d, id, lo, hi);
}

/* Sign of the exact sum of the n doubles t[0..n) (n <= 24), finite and
 * each at most 2^1020 in magnitude, as the validated points of a build are
 * (larger ones are scaled down first, exactly: a build refuses a nonzero
 * coordinate 2^400 times smaller than the largest).  Shewchuk's
 * grow-expansion with exact two-sums; the sign of a nonoverlapping
 * expansion is that of its largest nonzero component, the last one. */
static __attribute__((noinline)) int sum_sign_exact(double *t, int n, double big)
{
    if (big > 0x1p1016)
        for (int i = 0; i < n; i++) t[i] *= 0x1p-16;
    double e[24];
    int m = 0;
    for (int i = 0; i < n; i++) {
        double q = t[i];
        int k = 0;
        for (int j = 0; j < m; j++) {
            double s = q + e[j];
            double err = sum_err(q, e[j], s);
            q = s;
            if (err != 0.0) e[k++] = err;
        }
        if (q != 0.0) e[k++] = q;
        m = k;
    }
    if (m == 0) return 0;
    return e[m - 1] > 0.0 ? 1 : -1;
}

/* The filter inline (the construction's test calls it a few times a
 * test, on points on lines most of the insertion's tests, and a call cost
 * about as much as the filter), the expansion out of line. */
static inline int sum_sign(double *t, int n)
{
    double big = 0.0, abs_sum = 0.0, sum = 0.0;
    for (int i = 0; i < n; i++) {
        double a = fabs(t[i]);
        big = a > big ? a : big;
        abs_sum += a;
        sum += t[i];
    }
    /* the rounded sum of n <= 24 terms is off by less than 24 units of
     * roundoff of abs_sum (itself rounded by less than that), fewer than
     * the 64 of the margin: its sign is the exact one */
    if (!(big > 0x1p1016) && abs_sum > 0x1p-900 && fabs(sum) > 0x1p-47 * abs_sum)
        return sum > 0.0 ? 1 : -1;
    return sum_sign_exact(t, n, big);
}

/* The square S of section 6, each side as terms whose exact sum is twice
 * its coordinate: side 2k is the low one along axis k, 2k + 1 the high
 * one. */
typedef struct lex_square {
    double t[4][10];
    int n[4];
    /* per side, for side_sign's filter: the terms' rounded sum, in order,
     * the sum of their magnitudes and the largest */
    double sum[4], abs[4], big[4];
} lex_square;

static void put(lex_square *S, int j, const double *t, int n)
{
    double sum = 0.0, abs_sum = 0.0, big = 0.0;
    for (int i = 0; i < n; i++) {
        S->t[j][i] = t[i];
        double a = fabs(t[i]);
        sum += t[i], abs_sum += a, big = a > big ? a : big;
    }
    S->n[j] = n;
    S->sum[j] = sum, S->abs[j] = abs_sum, S->big[j] = big;
}

/* sign(v - side j) */
static int side_sign(const lex_square *S, int j, double v)
{
    double t[12];
    int n = S->n[j];
    if (n == 2 && S->t[j][0] == S->t[j][1]) /* a plain side */
        return (v > S->t[j][0]) - (v < S->t[j][0]);
    /* The filter of sum_sign on the terms v, v and the side's negated,
     * with the side's sums made once (put): x = 2v - sum is off the exact
     * 2v - (sum of the terms) by less than u |x| + (n - 1) u (sum of
     * magnitudes), u = 2^-53, n <= 10, so a margin of 64 units of the
     * magnitudes' sum (rounded by less than 12 units) decides its sign;
     * the same guards against overflow and subnormal sums. */
    double av = fabs(v), abs_sum = S->abs[j] + 2.0 * av;
    double big = S->big[j] > av ? S->big[j] : av;
    double x = (v + v) - S->sum[j];
    if (!(big > 0x1p1016) && abs_sum > 0x1p-900 && fabs(x) > 0x1p-47 * abs_sum)
        return x > 0.0 ? 1 : -1;
    t[0] = v, t[1] = v;
    for (int i = 0; i < n; i++) t[2 + i] = -S->t[j][i];
    return sum_sign(t, n + 2);
}

/* A sliding triple, u its long axis: p, q share an end line. */
static void slide_square(const double *p, const double *q, const double *lo,
                         const double *hi, int u, lex_square *S)
{
    const int w = 1 - u;
    double lu[2] = {lo[u], lo[u]}, hu[2] = {hi[u], hi[u]};
    put(S, 2 * u, lu, 2);
    put(S, 2 * u + 1, hu, 2);
    double lw[2] = {lo[w], lo[w]}, hw[2] = {hi[w], hi[w]};
    /* m against the segment of centres: m < hi_w - L/2 iff
     * pw + qw - 2 hi_w + (hi_u - lo_u) < 0 */
    double c1[6] = {p[w], q[w], -hi[w], -hi[w], hi[u], -lo[u]};
    double c2[6] = {p[w], q[w], -lo[w], -lo[w], -hi[u], lo[u]};
    if (sum_sign(c1, 6) < 0) { /* the highest square: [hi_w - L, hi_w] */
        double t[6] = {hi[w], hi[w], -hi[u], -hi[u], lo[u], lo[u]};
        put(S, 2 * w, t, 6);
        put(S, 2 * w + 1, hw, 2);
    } else if (sum_sign(c2, 6) > 0) { /* the lowest: [lo_w, lo_w + L] */
        double t[6] = {lo[w], lo[w], hi[u], hi[u], -lo[u], -lo[u]};
        put(S, 2 * w, lw, 2);
        put(S, 2 * w + 1, t, 6);
    } else { /* around m: m -/+ L/2 */
        double t0[4] = {p[w], q[w], -hi[u], lo[u]}, t1[4] = {p[w], q[w], hi[u], -lo[u]};
        put(S, 2 * w, t0, 4);
        put(S, 2 * w + 1, t1, 4);
    }
}

/* The middle point m (strictly inside the extent along u) on a side line
 * across u that e shares (top: the high one); f the third point.  S spans
 * [mu - r, mu + r] along u, mu = (m_u + e_u) / 2, with f on one end (r =
 * |f_u - mu|), and 2r along w from the shared line. */
static void shared_square(const double *m, const double *e, const double *f,
                          const double *lo, const double *hi, int u, int top,
                          lex_square *S)
{
    const int w = 1 - u;
    int right = f[u] > e[u];
    double fu[2] = {f[u], f[u]}, mu[6] = {m[u], m[u], e[u], e[u], -f[u], -f[u]};
    put(S, 2 * u, right ? mu : fu, right ? 6 : 2);
    put(S, 2 * u + 1, right ? fu : mu, right ? 2 : 6);
    /* twice the far side: 2 base -/+ 4r, 4r = g (4 f_u - 2 m_u - 2 e_u),
     * g = +1 when f is on the right */
    double g = right ? 1.0 : -1.0, sgn = top ? -1.0 : 1.0, base = top ? hi[w] : lo[w];
    double t[10] = {base, base};
    for (int i = 0; i < 4; i++) t[2 + i] = sgn * g * f[u];
    t[6] = t[7] = -sgn * g * m[u], t[8] = t[9] = -sgn * g * e[u];
    double b[2] = {base, base};
    put(S, 2 * w, top ? t : b, top ? 10 : 2);
    put(S, 2 * w + 1, top ? b : t, top ? 2 : 10);
}

/* d on the boundary of S.  Where d is on one side of S (not a corner)
 * whose line holds one vertex t of the triple (not at a corner), the cells'
 * tie-break speaks: near the centre, d and t are at the same L-infinity
 * distance, and the nearer in L2 owns it, so d conflicts iff it is nearer
 * the middle c of that side than t: sign((d - t)(d + t - 2 c)), exactly.
 * Otherwise, or where d is as near as t, 0: the index rule decides (on a
 * side holding two vertices, the sliding pair, the cells' rule made
 * insertion into points on ten vertical lines several times slower, with
 * cavities of hundreds of triangles that shrinking then cut back). */
static int lex_tie(const lex_square *S, const double *const P[3], const double *d,
                   const int sl[2], const int sh[2])
{
    int j0 = -1, on = 0;
    for (int k = 0; k < 2; k++) {
        if (sl[k] == 0) j0 = 2 * k, on++;
        if (sh[k] == 0) j0 = 2 * k + 1, on++;
    }
    if (on != 1) return 0;
    const int k = j0 / 2, w = 1 - k;
    int best = 1, any = 0; /* sign(|d - c| - |t - c|) */
    for (int i = 0; i < 3; i++) {
        const double *t = P[i];
        if (side_sign(S, j0, t[k]) != 0) continue;
        /* a second vertex on the side line (a corner one too) */
        if (any++) return 0;
        if (side_sign(S, 2 * w, t[w]) <= 0 || side_sign(S, 2 * w + 1, t[w]) >= 0)
            return 0;
        /* 2 (d + t - 2c) = 2 d + 2 t - (twice the low side) - (twice the high) */
        double x[24];
        int n = 0;
        x[n++] = d[w], x[n++] = d[w], x[n++] = t[w], x[n++] = t[w];
        for (int j = 0; j < S->n[2 * w]; j++) x[n++] = -S->t[2 * w][j];
        for (int j = 0; j < S->n[2 * w + 1]; j++) x[n++] = -S->t[2 * w + 1][j];
        int a = (d[w] > t[w]) - (d[w] < t[w]);
        best = a * sum_sign(x, n);
    }
    if (any != 1 || best == 0) return 0;
    return best < 0 ? 1 : -1;
}

/* The construction's test for a sliding triple in floating point, where
 * that is certain: what cvt_insquare_build answers, or 0 to leave it to the
 * exact path.  u is the long axis, the pair P[pi], P[qi] on one end line,
 * lo_u <= d_u <= hi_u.  Points on lines make nearly every test of the
 * insertion one of these, most of them ties (d on an end line, inside S
 * across), which the exact path decided in about a thousand
 * instructions.  The decisions, as in slide_square, side_sign and lex_tie:
 * the clamp of S (c1, c2), d against S's sides across u (twice each side:
 * lo2, hi2), and, for d on the end line of the single vertex t, t against
 * them and 2 d + 2 t - lo2 - hi2 (twice d + t minus twice the side's
 * middle).  Each is an exact sum of at most 12 terms of magnitude at most
 * M/2 (M below: twice the sum of the magnitudes of the coordinates used;
 * t's across u lies between lo_w and hi_w), so its rounded value, formed
 * by at most 11 additions of exact terms (doubling is exact), is off by
 * less than 11 u 6 M < 2^-46 M (u = 2^-53); a value beyond eps = 2^-44 M
 * has the exact sign.  Additions do not underflow (a sum in the subnormal
 * range is exact); 2^-900 < M < 2^1000 keeps everything finite and eps
 * a normal number.  Any value within
 * eps, or an exact tie the rules below do not settle, returns 0. */
static int slide_fast(const double *const P[3], const cvt_idx I[3], const double *d,
                      cvt_idx id, const double *lo, const double *hi, int u, int pi,
                      int qi, cvt_pred_counts *k)
{
    const int w = 1 - u;
    const double *p = P[pi], *q = P[qi];
    double M = 2.0 * (fabs(p[w]) + fabs(q[w]) + fabs(lo[w]) + fabs(hi[w]) + fabs(lo[u]) +
                      fabs(hi[u]) + fabs(d[w]));
    if (!(M < 0x1p1000 && M > 0x1p-900)) return 0;
    double eps = 0x1p-44 * M;
    double L = hi[u] - lo[u], s2 = p[w] + q[w];
    double c1 = (s2 - 2.0 * hi[w]) + L, c2 = (s2 - 2.0 * lo[w]) - L;
    if (!(fabs(c1) > eps) || !(fabs(c2) > eps)) return 0;
    double lo2, hi2; /* twice S's low and high side across u */
    if (c1 < 0.0) { /* the highest square */
        lo2 = 2.0 * hi[w] - 2.0 * L, hi2 = 2.0 * hi[w];
    } else if (c2 > 0.0) { /* the lowest */
        lo2 = 2.0 * lo[w], hi2 = 2.0 * lo[w] + 2.0 * L;
    } else { /* around the pair's middle */
        lo2 = s2 - L, hi2 = s2 + L;
    }
    double dl = 2.0 * d[w] - lo2, dh = 2.0 * d[w] - hi2;
    if (!(fabs(dl) > eps) || !(fabs(dh) > eps)) return 0;
    if (dl < 0.0 || dh > 0.0) return -1;
    if (d[u] > lo[u] && d[u] < hi[u]) return 1;
    /* d on an end line, strictly inside S across: a tie (counted once it
     * is decided here) */
    int nv = 0, t = -1; /* the vertices on d's end line */
    for (int i = 0; i < 3; i++)
        if (P[i][u] == d[u]) nv++, t = i;
    if (nv == 1) {
        /* lex_tie: the single vertex t on d's side line */
        const double *pt = P[t];
        double tl = 2.0 * pt[w] - lo2, th = 2.0 * pt[w] - hi2;
        if (!(fabs(tl) > eps) || !(fabs(th) > eps)) return 0;
        if (tl > 0.0 && th < 0.0) {
            double x = (2.0 * d[w] + 2.0 * pt[w]) - (lo2 + hi2);
            if (!(fabs(x) > eps)) return 0;
            int a = (d[w] > pt[w]) - (d[w] < pt[w]);
            int best = a * (x > 0.0 ? 1 : -1);
            if (best) {
                if (k) k->insquare_ties++;
                return best < 0 ? 1 : -1;
            }
        }
    }
    if (k) k->insquare_ties++;
    return tie_break(P, I, d, id, -1);
}

/* The construction's test (section 6): +1 or -1, never 0.  filter: the
 * in-square filter's answer for the same four points, or 0; for a triple
 * whose region is section 2's, a nonzero one stands. */
int cvt_insquare_build(const double *a, const double *b, const double *c,
                       const double *d, cvt_idx ia, cvt_idx ib, cvt_idx ic,
                       cvt_idx id, int filter, cvt_pred_counts *k)
{
    const double *const P[3] = {a, b, c};
    double lo[2], hi[2];
    lo[0] = min3(a[0], b[0], c[0]), hi[0] = max3(a[0], b[0], c[0]);
    lo[1] = min3(a[1], b[1], c[1]), hi[1] = max3(a[1], b[1], c[1]);
    int wh = cmp_diff(hi[0], lo[0], hi[1], lo[1]);
    lex_square S;
    int found = 0;
    /* the long axis u; with equal extents either may carry the case */
    for (int u = wh >= 0 ? 0 : 1; u <= (wh > 0 ? 0 : 1) && !found; u++) {
        const int w = 1 - u;
        int m = -1;
        for (int i = 0; i < 3; i++)
            if (P[i][u] > lo[u] && P[i][u] < hi[u]) m = i;
        if (m < 0) {
            if (wh == 0) continue; /* B is the square */
            /* sliding: S spans [lo_u, hi_u] along u (plain sides), and d
             * strictly beyond one is -1 whatever the other sides say
             * (below, a side strictly passed answers -1, and nothing else
             * is answered before all four are looked at); on points on
             * lines, d on another line than the strip's two */
            if (d[u] < lo[u] || d[u] > hi[u]) return -1;
            /* the pair on one end line */
            int pi = P[0][u] == P[1][u] || P[0][u] == P[2][u] ? 0 : 1;
            int qi = P[0][u] == P[1][u] ? 1 : 2;
            const cvt_idx I3[3] = {ia, ib, ic};
            int fast = slide_fast(P, I3, d, id, lo, hi, u, pi, qi, k);
            if (fast) return fast;
            slide_square(P[pi], P[qi], lo, hi, u, &S);
            found = 1;
            continue;
        }
        int top = P[m][w] == hi[w];
        if (!top && P[m][w] != lo[w]) continue;
        int e = -1, f = -1;
        for (int i = 0; i < 3; i++)
            if (i != m) {
                if (P[i][w] == P[m][w]) e = i;
                else f = i;
            }
        if (e < 0 || f < 0) continue;
        shared_square(P[m], P[e], P[f], lo, hi, u, top, &S);
        found = 1;
    }
    if (!found) return filter ? filter : cvt_insquare_exact(a, b, c, d, ia, ib, ic, id, k);
    int sl[2], sh[2];
    for (int j = 0; j < 2; j++) {
        sl[j] = side_sign(&S, 2 * j, d[j]);
        if (sl[j] < 0) return -1;
        sh[j] = side_sign(&S, 2 * j + 1, d[j]);
        if (sh[j] > 0) return -1;
    }
    if (sl[0] > 0 && sl[1] > 0 && sh[0] < 0 && sh[1] < 0) return 1;
    if (k) k->insquare_ties++;
    /* one vertex on d's side: d is not in the closed triangle (that takes
     * an edge along the side), so rule (a) does not speak */
    int lt = lex_tie(&S, P, d, sl, sh);
    if (lt) return lt;
    const cvt_idx I[3] = {ia, ib, ic};
    return tie_break(P, I, d, id, -1);
}

/* The conflict region R of (a, b, c) (section 2) for searches over it:
 * box = {x0, x1, y0, y1}; a side on a side line of B (every side but the
 * one an (U) square hangs out to) is that coordinate exactly, and bit i of
 * *rounded is set for side i when it is rounded (base + (p - q), up to
 * two roundings).  Returns the kind as cvt_linf_circumsquare does (0: no
 * circumsquare, box and *rounded untouched). */
int cvt_insquare_region(const double *a, const double *b, const double *c,
                        double box[4], int *rounded)
{
    const double *const P[3] = {a, b, c};
    region r;
    bbox(P, &r);
    classify(P, &r);
    if (r.kind == KIND_NONE) return 0;
    const side sd[4] = {r.x0, r.x1, r.y0, r.y1};
    *rounded = 0;
    for (int i = 0; i < 4; i++) {
        box[i] = sd[i].off ? sd[i].base + (sd[i].p - sd[i].q) : sd[i].base;
        if (sd[i].off) *rounded |= 1 << i;
    }
    return r.kind;
}

/* The L-infinity circumsquare of (a, b, c) (section 5): centre (cx, cy) and
 * half its side.  Returns 1 when it is unique, 2 when it slides (the centre
 * returned is the middle of the segment of centres), 0 when no circumsquare
 * exists (a staircase, section 1 (N)); then the outputs are untouched.
 * Smallest size always; outputs are rounded, never used for topology. */
int cvt_linf_circumsquare(const double *a, const double *b, const double *c,
                          double *cx, double *cy, double *half)
{
    const double *const P[3] = {a, b, c};
    region r;
    bbox(P, &r);
    classify(P, &r);
    if (r.kind == KIND_NONE) return 0;
    double xmin = r.xmin, xmax = r.xmax, ymin = r.ymin, ymax = r.ymax;
    /* halves first: no overflow for any finite input */
    if (r.wide) {
        double h = 0.5 * xmax - 0.5 * xmin;
        *half = h;
        *cx = 0.5 * xmin + 0.5 * xmax;
        if (r.y0.off) *cy = ymax - h; /* y0 = ymax - W: m on the top */
        else if (r.y1.off) *cy = ymin + h;
        else *cy = 0.5 * ymin + 0.5 * ymax;
    } else {
        double h = 0.5 * ymax - 0.5 * ymin;
        *half = h;
        *cy = 0.5 * ymin + 0.5 * ymax;
        if (r.x0.off) *cx = xmax - h;
        else if (r.x1.off) *cx = xmin + h;
        else *cx = 0.5 * xmin + 0.5 * xmax;
    }
    return r.kind;
}
