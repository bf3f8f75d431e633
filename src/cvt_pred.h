/* cvt_pred: the geometric predicates.  Nothing else in cvt compares a
 * geometric determinant with zero.
 *
 * L2 predicates are filtered: a floating-point evaluation with a forward error
 * bound, and exact expansion arithmetic (written here) when the bound cannot
 * certify the sign.  The *_sos variants never return 0 for the inputs the
 * triangulation gives them: exact ties are broken by a symbolic perturbation
 * ordered by point index, so the result depends only on coordinates and
 * indices, never on memory addresses or evaluation order.
 *
 * Points are `const double *p` with p[0] = x, p[1] = y.  Inputs must be
 * finite; the triangulation checks that at its entry point.  The file must be
 * compiled without floating-point contraction (-ffp-contract=off).
 */
#ifndef CVT_PRED_H
#define CVT_PRED_H

#include <math.h>

#include "cvt_base.h"

/* Counters the predicates bump when given a non-NULL pointer (cheap: one
 * increment per call).  "exact" counts evaluations the filter could not
 * decide; "sos" counts exact ties resolved by the symbolic perturbation. */
typedef struct cvt_pred_counts {
    uint64_t orient, orient_exact;
    uint64_t incircle, incircle_exact, incircle_sos;
    uint64_t insquare, insquare_ties;
} cvt_pred_counts;

/* The fast paths of the L2 predicates are inline here, because the
 * triangulation calls them a dozen times a point and a call costs about as
 * much as the filter itself; the exact fallbacks live out of line in
 * cvt_pred.c.  Every includer is compiled with -ffp-contract=off (the
 * Makefile's CFLAGS), which the error bounds below depend on. */
#if defined(__GNUC__) || defined(__clang__)
#define CVT_PRED_LIKELY(x) __builtin_expect(!!(x), 1)
#define CVT_PRED_UNLIKELY(x) __builtin_expect(!!(x), 0)
#define CVT_PRED_INLINE __attribute__((always_inline))
#else
#define CVT_PRED_LIKELY(x) (x)
#define CVT_PRED_UNLIKELY(x) (x)
#define CVT_PRED_INLINE
#endif

/* Shewchuk's ccwerrboundA and iccerrboundA, (3 + 16 eps) eps and
 * (10 + 96 eps) eps with eps = 2^-53, enlarged by a factor 1 + 2^-10 whose
 * excess pays for the absolute error of subnormal products (see the
 * underflow notes in cvt_pred.c), so that the filters never compute with
 * subnormal numbers. */
#define CVT_ORIENT_ERR ((3.0 + 16.0 * 0x1p-53) * 0x1p-53 * (1.0 + 0x1p-10))
#define CVT_INCIRCLE_ERR ((10.0 + 96.0 * 0x1p-53) * 0x1p-53 * (1.0 + 0x1p-10))

/* Filters: +1 or -1 when the floating-point evaluation certifies the sign of
 * orient2d (resp. incircle), 0 when it cannot (never a certified zero).  Any
 * NaN or infinite input gives 0, which callers may use to route special
 * vertices to the slow path.  Underflow: cvt_pred.c, filter notes. */
static inline int cvt_orient2d_filter(const double *a, const double *b,
                                      const double *c)
{
    double l = (a[0] - c[0]) * (b[1] - c[1]);
    double r = (a[1] - c[1]) * (b[0] - c[0]);
    double det = l - r;
    double perm = fabs(l) + fabs(r);
    double bound = CVT_ORIENT_ERR * perm;
    if (!(perm >= 0x1p-1010)) return 0; /* also catches NaN */
    return (det > bound) - (-det > bound);
}

static inline int cvt_incircle_filter(const double *a, const double *b,
                                      const double *c, const double *d)
{
    double adx = a[0] - d[0], ady = a[1] - d[1];
    double bdx = b[0] - d[0], bdy = b[1] - d[1];
    double cdx = c[0] - d[0], cdy = c[1] - d[1];
    double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    double cdxady = cdx * ady, adxcdy = adx * cdy;
    double adxbdy = adx * bdy, bdxady = bdx * ady;
    double alift = adx * adx + ady * ady;
    double blift = bdx * bdx + bdy * bdy;
    double clift = cdx * cdx + cdy * cdy;
    double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) +
                 clift * (adxbdy - bdxady);
    double perm = (fabs(bdxcdy) + fabs(cdxbdy)) * alift +
                  (fabs(cdxady) + fabs(adxcdy)) * blift +
                  (fabs(adxbdy) + fabs(bdxady)) * clift;
    double bound = CVT_INCIRCLE_ERR * perm;
    if (!(perm * 0x1p1007 >= (alift + blift) + (clift + 0x1p12))) return 0;
    return (det > bound) - (-det > bound);
}

/* The exact evaluations behind the filters (out of line, cvt_pred.c).
 * cvt_incircle_sos_exact is cvt_incircle_sos without its filter: the exact
 * sign, then the symbolic tie-break. */
int cvt_orient2d_exact(const double *a, const double *b, const double *c);
int cvt_incircle_exact(const double *a, const double *b, const double *c,
                       const double *d);
int cvt_incircle_sos_exact(const double *a, const double *b, const double *c,
                           const double *d, cvt_idx ia, cvt_idx ib, cvt_idx ic,
                           cvt_idx id, cvt_pred_counts *k);

/* Sign of the signed area of (a, b, c): +1 counter-clockwise, -1 clockwise,
 * 0 collinear.  Exact. */
static inline int cvt_orient2d(const double *a, const double *b,
                               const double *c, cvt_pred_counts *k)
{
    int s = cvt_orient2d_filter(a, b, c);
    if (k) k->orient++;
    if (CVT_PRED_LIKELY(s != 0)) return s;
    if (k) k->orient_exact++;
    return cvt_orient2d_exact(a, b, c);
}

/* Sign of the in-circle determinant: +1 when d lies strictly inside the circle
 * through the counter-clockwise triangle (a, b, c), -1 outside, 0 on it.
 * Exact.  For a clockwise (a, b, c) the sign is reversed. */
static inline int cvt_incircle(const double *a, const double *b,
                               const double *c, const double *d,
                               cvt_pred_counts *k)
{
    int s = cvt_incircle_filter(a, b, c, d);
    if (k) k->incircle++;
    if (CVT_PRED_LIKELY(s != 0)) return s;
    if (k) k->incircle_exact++;
    return cvt_incircle_exact(a, b, c, d);
}

/* cvt_incircle with exact ties broken by Simulation of Simplicity: point i is
 * lifted to |p_i|^2 - eps_i, eps_i infinitesimal and strictly ordered by index
 * (a generic weighted Delaunay triangulation), so the result is the sign of a
 * perturbed determinant: alternating in its four arguments and consistent
 * across all quadruples.  ia..id are the points' indices, pairwise distinct.
 * Returns 0 only if all four points are collinear. */
static inline int cvt_incircle_sos(const double *a, const double *b,
                                   const double *c, const double *d,
                                   cvt_idx ia, cvt_idx ib, cvt_idx ic,
                                   cvt_idx id, cvt_pred_counts *k)
{
    int s = cvt_incircle_filter(a, b, c, d);
    if (k) k->incircle++;
    if (CVT_PRED_LIKELY(s != 0)) return s;
    return cvt_incircle_sos_exact(a, b, c, d, ia, ib, ic, id, k);
}

/* The decisive cases of the L-infinity conflict test, inline (the
 * triangulation calls it about twenty times a point): +1 or -1 when they
 * settle cvt_insquare's answer, 0 otherwise (never a wrong sign).
 *
 * With B = [xmin, xmax] x [ymin, ymax] the bounding box of (a, b, c), W x H
 * its extents and L = max(W, H), the conflict region R (cvt_pred_linf.c,
 * sections 1 and 2) is B, or B grown across its shorter axis to length L,
 * away from the side line of B that holds the point lying strictly between
 * the other two along the longer axis (section 1 (U)).  So each side of R
 * is a comparison of an extent with the distance from d to the opposite
 * side line of B: d is inside R's low side in x when xmax - dx is less than
 * R's width, W for a plain side (that is dx > xmin) and L for a grown one.
 * Every decision compares one of W and H with one of xmax - dx, dx - xmin,
 * ymax - dy and dy - ymin.
 *
 * Exactness: rounding to nearest is monotone, so fl(X) > fl(Y) for two
 * differences of doubles implies X > Y (through overflow, too); equal
 * rounded values decide nothing (0).  Which extent a side takes depends on
 * W against H, compared rounded: where fl(W) = fl(H), both choices are the
 * same double, and the comparison is exact whichever of W and H the side
 * really takes.  Inputs must be finite.
 *
 * No branches: whether d conflicts is a coin toss for the branch predictor,
 * and a branch that settled the common cases early (d strictly inside B, or
 * beyond L from a far side line) and classified the triple only for the
 * rest made the L-inf build about a sixth slower than always classifying.  The
 * lanes of the vectors below are (x, y). */
#if defined(__SSE2__) && !defined(CVT_PRED_SCALAR)
#define CVT_INSQUARE_SSE2 1
#include <emmintrin.h>
#ifdef __SSE4_1__
#include <smmintrin.h>
#endif
#endif

/* A triangle prepared for cvt_insquare_filter_tri: its box B as
 * lo = (xmin, ymin), hi = (xmax, ymax), and the extents R's sides compare
 * with: ext_lo[0] for R's low side in x (W, or L where that side is grown),
 * ext_lo[1] for the low side in y, ext_hi for the high sides. */
typedef struct cvt_insquare_tri {
    double lo[2], hi[2], ext_lo[2], ext_hi[2];
} cvt_insquare_tri;

#ifdef CVT_INSQUARE_SSE2
/* Part of the classification in cvt_insquare_ext_: for each axis, whether a
 * point lies on the high side line (hi) or the low one (lo) of that axis and
 * strictly between the side lines of the other axis.  Lane x of *on_hi:
 * x = xmax and ymin < y < ymax; lane y: y = ymax and xmin < x < xmax. */
static inline CVT_PRED_INLINE void cvt_insquare_side_(__m128d p, __m128d lo, __m128d hi,
                                                      __m128d *on_lo, __m128d *on_hi)
{
    __m128d eq_lo = _mm_cmpeq_pd(p, lo), eq_hi = _mm_cmpeq_pd(p, hi);
    __m128d end = _mm_or_pd(eq_lo, eq_hi);
    end = _mm_shuffle_pd(end, end, 1); /* (y at an end, x at an end) */
    *on_lo = _mm_or_pd(*on_lo, _mm_andnot_pd(end, eq_lo));
    *on_hi = _mm_or_pd(*on_hi, _mm_andnot_pd(end, eq_hi));
}

/* The extents of cvt_insquare_tri for points a, b, c loaded as (x, y), with
 * their box lo, hi. */
static inline CVT_PRED_INLINE void cvt_insquare_ext_(__m128d pa, __m128d pb, __m128d pc,
                                                     __m128d lo, __m128d hi,
                                                     __m128d *ext_lo, __m128d *ext_hi)
{
    __m128d e = _mm_sub_pd(hi, lo);       /* (W, H) */
    __m128d es = _mm_shuffle_pd(e, e, 1); /* (H, W) */
    __m128d on_lo = _mm_setzero_pd(), on_hi = _mm_setzero_pd();
    cvt_insquare_side_(pa, lo, hi, &on_lo, &on_hi);
    cvt_insquare_side_(pb, lo, hi, &on_lo, &on_hi);
    cvt_insquare_side_(pc, lo, hi, &on_lo, &on_hi);
    /* lane x: H > W, lane y: W > H, so that lane x of on_hi & across is
     * "the triple is tall and its y-middle point is on x = xmax": R's low
     * side in x moves out to xmax - H.  A high side grows only when the low
     * one does not (section 1: the middle point is tested on the high line
     * first; both hold only for a flat triple). */
    __m128d across = _mm_cmpgt_pd(es, e);
    __m128d grow_lo = _mm_and_pd(on_hi, across);
    __m128d grow_hi = _mm_andnot_pd(on_hi, _mm_and_pd(on_lo, across));
#ifdef __SSE4_1__
    *ext_lo = _mm_blendv_pd(e, es, grow_lo);
    *ext_hi = _mm_blendv_pd(e, es, grow_hi);
#else
    *ext_lo = _mm_or_pd(_mm_and_pd(grow_lo, es), _mm_andnot_pd(grow_lo, e));
    *ext_hi = _mm_or_pd(_mm_and_pd(grow_hi, es), _mm_andnot_pd(grow_hi, e));
#endif
}

/* The filter's decision for d loaded as (x, y). */
static inline CVT_PRED_INLINE int cvt_insquare_test_(__m128d lo, __m128d hi, __m128d ext_lo,
                                                     __m128d ext_hi, __m128d pd)
{
    __m128d far_hi = _mm_sub_pd(hi, pd); /* xmax - dx, ymax - dy: low sides */
    __m128d far_lo = _mm_sub_pd(pd, lo); /* dx - xmin, dy - ymin: high sides */
    int in = _mm_movemask_pd(_mm_and_pd(_mm_cmpgt_pd(ext_lo, far_hi),
                                        _mm_cmpgt_pd(ext_hi, far_lo))) == 3;
    int out = _mm_movemask_pd(_mm_or_pd(_mm_cmplt_pd(ext_lo, far_hi),
                                        _mm_cmplt_pd(ext_hi, far_lo))) != 0;
    return in - out;
}
#endif

/* The bounding box of (a, b, c) as cvt_insquare_filter_box takes it:
 * box = {xmin, xmax, ymin, ymax}. */
static inline CVT_PRED_INLINE void cvt_insquare_box(const double *a, const double *b,
                                    const double *c, double box[4])
{
    /* one comparison per minimum and maximum, which compiles to min and
     * max instructions rather than branches */
    double xmin = a[0] < b[0] ? a[0] : b[0], xmax = a[0] > b[0] ? a[0] : b[0];
    double ymin = a[1] < b[1] ? a[1] : b[1], ymax = a[1] > b[1] ? a[1] : b[1];
    box[0] = c[0] < xmin ? c[0] : xmin, box[1] = c[0] > xmax ? c[0] : xmax;
    box[2] = c[1] < ymin ? c[1] : ymin, box[3] = c[1] > ymax ? c[1] : ymax;
}

/* Prepares triangle (a, b, c) for the filter, box = {xmin, xmax, ymin,
 * ymax} its bounding box (cvt_insquare_box). */
static inline CVT_PRED_INLINE void cvt_insquare_prepare_box(const double *a, const double *b,
                                                            const double *c,
                                                            const double box[4],
                                                            cvt_insquare_tri *q)
{
#ifdef CVT_INSQUARE_SSE2
    __m128d lo = _mm_unpacklo_pd(_mm_load_sd(box), _mm_load_sd(box + 2));
    __m128d hi = _mm_unpacklo_pd(_mm_load_sd(box + 1), _mm_load_sd(box + 3));
    __m128d el, eh;
    cvt_insquare_ext_(_mm_loadu_pd(a), _mm_loadu_pd(b), _mm_loadu_pd(c), lo, hi, &el, &eh);
    _mm_storeu_pd(q->lo, lo);
    _mm_storeu_pd(q->hi, hi);
    _mm_storeu_pd(q->ext_lo, el);
    _mm_storeu_pd(q->ext_hi, eh);
#else
    /* the steps of cvt_insquare_ext_, one axis at a time */
    double xmin = box[0], xmax = box[1], ymin = box[2], ymax = box[3];
    double w = xmax - xmin, h = ymax - ymin;
    const double *P[3] = {a, b, c};
    int right = 0, left = 0, top = 0, bottom = 0;
    for (int i = 0; i < 3; i++) {
        const double *p = P[i];
        int xend = (p[0] == xmin) | (p[0] == xmax), yend = (p[1] == ymin) | (p[1] == ymax);
        right |= !yend & (p[0] == xmax), left |= !yend & (p[0] == xmin);
        top |= !xend & (p[1] == ymax), bottom |= !xend & (p[1] == ymin);
    }
    int tall = h > w, wide = w > h;
    q->lo[0] = xmin, q->lo[1] = ymin, q->hi[0] = xmax, q->hi[1] = ymax;
    q->ext_lo[0] = tall & right ? h : w, q->ext_hi[0] = tall & !right & left ? h : w;
    q->ext_lo[1] = wide & top ? w : h, q->ext_hi[1] = wide & !top & bottom ? w : h;
#endif
}

/* cvt_insquare_prepare_box with the box worked out here. */
static inline CVT_PRED_INLINE void cvt_insquare_prepare(const double *a, const double *b,
                                                        const double *c, cvt_insquare_tri *q)
{
#ifdef CVT_INSQUARE_SSE2
    __m128d pa = _mm_loadu_pd(a), pb = _mm_loadu_pd(b), pc = _mm_loadu_pd(c);
    __m128d lo = _mm_min_pd(_mm_min_pd(pa, pb), pc), hi = _mm_max_pd(_mm_max_pd(pa, pb), pc);
    __m128d el, eh;
    cvt_insquare_ext_(pa, pb, pc, lo, hi, &el, &eh);
    _mm_storeu_pd(q->lo, lo);
    _mm_storeu_pd(q->hi, hi);
    _mm_storeu_pd(q->ext_lo, el);
    _mm_storeu_pd(q->ext_hi, eh);
#else
    double box[4];
    cvt_insquare_box(a, b, c, box);
    cvt_insquare_prepare_box(a, b, c, box, q);
#endif
}

/* The filter on a prepared triangle, for several points d tested against
 * one triangle: the value cvt_insquare_filter gives. */
static inline CVT_PRED_INLINE int cvt_insquare_filter_tri(const cvt_insquare_tri *q,
                                                          const double *d)
{
#ifdef CVT_INSQUARE_SSE2
    return cvt_insquare_test_(_mm_loadu_pd(q->lo), _mm_loadu_pd(q->hi), _mm_loadu_pd(q->ext_lo),
                              _mm_loadu_pd(q->ext_hi), _mm_loadu_pd(d));
#else
    double fx_hi = q->hi[0] - d[0], fx_lo = d[0] - q->lo[0];
    double fy_hi = q->hi[1] - d[1], fy_lo = d[1] - q->lo[1];
    int in = (q->ext_lo[0] > fx_hi) & (q->ext_hi[0] > fx_lo) & (q->ext_lo[1] > fy_hi) &
             (q->ext_hi[1] > fy_lo);
    int out = (q->ext_lo[0] < fx_hi) | (q->ext_hi[0] < fx_lo) | (q->ext_lo[1] < fy_hi) |
              (q->ext_hi[1] < fy_lo);
    return in - out;
#endif
}

/* cvt_insquare_filter with the box of (a, b, c) computed by the caller. */
static inline CVT_PRED_INLINE int cvt_insquare_filter_box(const double *a, const double *b,
                                          const double *c,
                                          const double box[4],
                                          const double *d)
{
    cvt_insquare_tri q;
    cvt_insquare_prepare_box(a, b, c, box, &q);
    return cvt_insquare_filter_tri(&q, d);
}

static inline CVT_PRED_INLINE int cvt_insquare_filter(const double *a, const double *b,
                                                      const double *c, const double *d)
{
#ifdef CVT_INSQUARE_SSE2
    __m128d pa = _mm_loadu_pd(a), pb = _mm_loadu_pd(b), pc = _mm_loadu_pd(c);
    __m128d lo = _mm_min_pd(_mm_min_pd(pa, pb), pc), hi = _mm_max_pd(_mm_max_pd(pa, pb), pc);
    __m128d el, eh;
    cvt_insquare_ext_(pa, pb, pc, lo, hi, &el, &eh);
    return cvt_insquare_test_(lo, hi, el, eh, _mm_loadu_pd(d));
#else
    double box[4];
    cvt_insquare_box(a, b, c, box);
    return cvt_insquare_filter_box(a, b, c, box, d);
#endif
}

/* cvt_insquare without its filter (out of line, cvt_pred_linf.c): counts
 * ties only. */
int cvt_insquare_exact(const double *a, const double *b, const double *c,
                       const double *d, cvt_idx ia, cvt_idx ib, cvt_idx ic,
                       cvt_idx id, cvt_pred_counts *k);

/* L-infinity conflict test of the Bowyer-Watson insertion (source 1): +1 when
 * d conflicts with the counter-clockwise triangle (a, b, c), i.e. lies inside
 * its L-infinity circumsquare, -1 when it does not.  Never 0: ties (d on the
 * square's boundary) are broken by index, deterministically.  The rules for
 * sliding squares (test against the rectangle common to all of them), for
 * several sizes (the smallest wins) and for triples with no circumsquare are
 * documented in cvt_pred_linf.c.  Exact: the filter above, then exact
 * comparisons of coordinate differences. */
static inline int cvt_insquare(const double *a, const double *b,
                               const double *c, const double *d, cvt_idx ia,
                               cvt_idx ib, cvt_idx ic, cvt_idx id,
                               cvt_pred_counts *k)
{
    int s = cvt_insquare_filter(a, b, c, d);
    if (k) k->insquare++;
    if (CVT_PRED_LIKELY(s != 0)) return s;
    return cvt_insquare_exact(a, b, c, d, ia, ib, ic, id, k);
}

/* cvt_insquare without the tie-break: +1 when d lies strictly inside the
 * conflict region of the counter-clockwise triangle (a, b, c), -1 strictly
 * outside, 0 on its boundary.  Exact. */
int cvt_insquare_strict(const double *a, const double *b, const double *c,
                        const double *d);

/* The construction's conflict test (cvt_pred_linf.c, section 6): the
 * in-square test, except that a sliding triple, or one whose middle point
 * shares its side line with another, tests the square of its circumsquares
 * that the cells' diagram meets, which contains the test's region.
 * Insertion uses it; the flip passes after it use cvt_insquare.  filter:
 * the in-square filter's answer when known (see cvt_dt.c). */
int cvt_insquare_build(const double *a, const double *b, const double *c,
                       const double *d, cvt_idx ia, cvt_idx ib, cvt_idx ic,
                       cvt_idx id, int filter, cvt_pred_counts *k);

/* The conflict region's box of the triangle (a, b, c), for searches over
 * it: box = {x0, x1, y0, y1}, a side exact where it lies on a side line of
 * the bounding box, and bit i of *rounded set when side i is rounded.
 * Returns the kind as cvt_linf_circumsquare does (0: no circumsquare, box
 * untouched).  See cvt_pred_linf.c. */
int cvt_insquare_region(const double *a, const double *b, const double *c,
                        double box[4], int *rounded);

/* Exact sign of (a - b) - (c - d) for finite doubles: the basic comparison of
 * coordinate differences the L-infinity predicates are built from. */
int cvt_cmp_diff(double a, double b, double c, double d);

/* The L-infinity circumcentre of (a, b, c): the centre (cx, cy) and half
 * side of the smallest axis-aligned square through the three points.
 * Returns 1 when that square is unique, 2 when it slides (then the centre
 * is the middle of the segment of centres), 0 when no square exists (a
 * monotone staircase).  See cvt_pred_linf.c. */
int cvt_linf_circumsquare(const double *a, const double *b, const double *c,
                          double *cx, double *cy, double *half);

#endif
