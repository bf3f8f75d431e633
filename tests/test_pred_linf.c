/* Tests of the L-infinity predicates (src/cvt_pred_linf.c).
 *
 * Oracles:
 * - cvt_cmp_diff: __int128 arithmetic on scaled integers, and a wide
 *   fixed-point sum (2200 bits) that holds any four finite doubles exactly;
 * - cvt_insquare away from ties: circumsquares found by enumerating every
 *   integer square around small integer triples (no use of the closed form),
 *   the conflict region being the common part of the smallest ones;
 * - ties: the documented rule restated with exact integer orientations
 *   instead of the perimeter walk the library uses, plus cyclic shifts,
 *   quarter-turns, mirror images, exact scalings and translations;
 * - a point in the closed triangle always conflicts;
 * - four points on one square's boundary: exactly one diagonal survives.
 */
#include <float.h>
#include <stdint.h>
#include <stdlib.h>
#include <time.h>

#include "cvt_pred.h"
#include "harness.h"

int cvt_linf_circumsquare(const double *a, const double *b, const double *c,
                          double *cx, double *cy, double *half);

static cvt_rng rng;

static int64_t rnd_int(int64_t lo, int64_t hi) /* inclusive */
{
    return lo + (int64_t)(cvt_rng_next(&rng) % (uint64_t)(hi - lo + 1));
}

/* ---- wide fixed-point oracle for sign(a - b - c + d) ---- */

#define WW 36 /* 36 * 64 bits > 1074 + 1024 + carries */

static void wide_add(uint64_t *w, double x)
{
    if (x == 0) return;
    int e;
    double f = frexp(fabs(x), &e); /* |x| = f 2^e, 0.5 <= f < 1 */
    uint64_t m = (uint64_t)ldexp(f, 53);
    int sh = e - 53 + 1074; /* |x| = m 2^(sh - 1074) */
    while (sh < 0) { m >>= 1; sh++; } /* subnormals: only zero bits go */
    int word = sh / 64, bit = sh % 64;
    unsigned __int128 v = (unsigned __int128)m << bit;
    for (int i = word; i < WW && v; i++) {
        unsigned __int128 t = (unsigned __int128)w[i] + (uint64_t)v;
        w[i] = (uint64_t)t;
        v = (v >> 64) + (t >> 64);
    }
}

static int wide_sign(double a, double b, double c, double d)
{
    uint64_t pos[WW] = {0}, neg[WW] = {0};
    double v[4] = {a, -b, -c, d};
    for (int i = 0; i < 4; i++) wide_add(v[i] > 0 ? pos : neg, v[i]);
    for (int i = WW - 1; i >= 0; i--) {
        if (pos[i] > neg[i]) return 1;
        if (pos[i] < neg[i]) return -1;
    }
    return 0;
}

static int sgn128(__int128 x) { return (x > 0) - (x < 0); }

static void test_cmp_diff_int128(void)
{
    /* values A_i 2^(e + k_i): exact as integers times 2^e */
    static const int bases[] = {-1074, -1060, -600, -40, 0, 30, 500, 900, 960};
    for (int it = 0; it < 200000; it++) {
        int e = bases[it % 9];
        int64_t A[4];
        int kk[4];
        __int128 Z[4];
        for (int i = 0; i < 4; i++) {
            int bits = (int)rnd_int(1, 53);
            A[i] = rnd_int(-(((int64_t)1 << bits) - 1), ((int64_t)1 << bits) - 1);
            kk[i] = (int)rnd_int(0, 60);
        }
        if (it % 3 == 0) { /* near tie: a - b = c - d + small */
            kk[3] = kk[2] = kk[1] = kk[0];
            int64_t lim = ((int64_t)1 << 52) - 1;
            A[0] = rnd_int(-lim / 2, lim / 2);
            A[1] = rnd_int(-lim / 2, lim / 2);
            A[2] = rnd_int(-lim / 2, lim / 2);
            A[3] = A[2] - A[0] + A[1] + rnd_int(-2, 2);
            if (A[3] > lim || A[3] < -lim) A[3] = 0;
        }
        double x[4];
        for (int i = 0; i < 4; i++) {
            if (e + kk[i] + 53 > 1023) kk[i] = 1023 - 53 - e;
            x[i] = ldexp((double)A[i], e + kk[i]);
            Z[i] = (__int128)A[i] * ((__int128)1 << kk[i]);
        }
        int want = sgn128(Z[0] - Z[1] - Z[2] + Z[3]);
        int got = cvt_cmp_diff(x[0], x[1], x[2], x[3]);
        CHECK_MSG(got == want, "%a %a %a %a: got %d want %d", x[0], x[1], x[2],
                  x[3], got, want);
    }
}

static double rnd_double_any(void)
{
    /* any finite double, exponents spread over the whole range */
    double m = cvt_rng_uniform(&rng) + 0.5;
    int e = (int)rnd_int(-1080, 1024);
    double x = ldexp(m, e);
    if (isinf(x)) x = DBL_MAX;
    return (cvt_rng_next(&rng) & 1) ? -x : x;
}

static void test_cmp_diff_wide(void)
{
    /* the wide oracle against itself on a known case first */
    CHECK(wide_sign(1.0, 0.5, 0.25, 0.25) == 1);
    CHECK(wide_sign(1.0, 0.5, 0.25, -0.25) == 0);
    CHECK(wide_sign(DBL_MAX, -DBL_MAX, DBL_MAX, -DBL_MAX) == 0);
    const double tiny = 4.9406564584124654e-324, big = DBL_MAX;
    const double cases[][4] = {
        {big, -big, big, -big},
        {big, -big, big, -nextafter(big, 0)},
        {big, -nextafter(big, 0), big, -big},
        {-big, big, -big, nextafter(big, 0)},
        {big, big, tiny, 0},
        {ldexp(1, 1023), ldexp(1, 1023), 0, tiny},
        {big, -big, big, -big + ldexp(1, 971)},
        {tiny, 0, 0, tiny},
        {tiny, -tiny, tiny, 0},
        {0x1p-1022, 0x1p-1074, 0x1p-1023, -0x1p-1023},
        {1e308, -1e308, 1e308, -1e308},
        {1e308, -1e308, 1.5e308, -0.5e308},
        {1.0, 0x1p-1074, 1.0, 0.0},
        {0x1p1000, 0x1p-1000, 0x1p1000, 0x1p-1000},
        {-0.0, 0.0, 0.0, -0.0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const double *v = cases[i];
        int want = wide_sign(v[0], v[1], v[2], v[3]);
        int got = cvt_cmp_diff(v[0], v[1], v[2], v[3]);
        CHECK_MSG(got == want, "case %zu: got %d want %d", i, got, want);
    }
    for (int it = 0; it < 300000; it++) {
        double v[4];
        for (int i = 0; i < 4; i++) v[i] = rnd_double_any();
        if (it & 1) {
            /* near tie: d next to c - (a - b), walked by ulps */
            double d0 = v[2] - (v[0] - v[1]);
            if (isinf(d0)) d0 = (d0 > 0 ? big : -big);
            v[3] = d0;
            int steps = (int)rnd_int(-3, 3);
            for (int s = 0; s < abs(steps); s++)
                v[3] = nextafter(v[3], steps > 0 ? INFINITY : -INFINITY);
            if (isinf(v[3])) v[3] = d0;
        }
        if (it % 5 == 0) v[1] = nextafter(v[0], (it & 2) ? INFINITY : -INFINITY);
        for (int i = 0; i < 4; i++)
            if (isinf(v[i])) v[i] = v[i] > 0 ? big : -big;
        int want = wide_sign(v[0], v[1], v[2], v[3]);
        int got = cvt_cmp_diff(v[0], v[1], v[2], v[3]);
        CHECK_MSG(got == want, "%a %a %a %a: got %d want %d", v[0], v[1], v[2],
                  v[3], got, want);
    }
}

/* ---- brute-force circumsquares on small integers ---- */

typedef struct { int64_t x, y; } ipt;

static int64_t iorient(ipt a, ipt b, ipt c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

static int on_square(ipt p, int64_t l, int64_t t, int64_t s)
{
    int in = p.x >= l && p.x <= l + s && p.y >= t && p.y <= t + s;
    return in && (p.x == l || p.x == l + s || p.y == t || p.y == t + s);
}

typedef struct {
    int kind;       /* 0 none, 1 unique, 2 sliding (as the library's) */
    int64_t x0, x1, y0, y1; /* the common part of the smallest squares */
    int64_t side;
    int mid;        /* kind 0: the vertex strictly inside the box */
} oracle_sq;

/* Every integer square [l, l+s] x [t, t+s] with the three points on its
 * boundary, smallest s first.  Integer squares suffice: the sides of a
 * circumsquare lie on lines through the points, or slide between such
 * positions, and the extreme positions are integer. */
static oracle_sq brute_square(const ipt P[3])
{
    int64_t lo = P[0].x, hi = P[0].x;
    for (int i = 0; i < 3; i++) {
        if (P[i].x < lo) lo = P[i].x;
        if (P[i].y < lo) lo = P[i].y;
        if (P[i].x > hi) hi = P[i].x;
        if (P[i].y > hi) hi = P[i].y;
    }
    int64_t span = hi - lo;
    oracle_sq o = {0, 0, 0, 0, 0, 0, -1};
    for (int64_t s = 1; s <= 3 * span + 2 && !o.kind; s++) {
        int n = 0;
        for (int64_t l = lo - 3 * span - 2; l <= hi; l++)
            for (int64_t t = lo - 3 * span - 2; t <= hi; t++) {
                if (!on_square(P[0], l, t, s) || !on_square(P[1], l, t, s) ||
                    !on_square(P[2], l, t, s))
                    continue;
                if (n == 0) {
                    o.x0 = l, o.x1 = l + s, o.y0 = t, o.y1 = t + s;
                } else {
                    if (l > o.x0) o.x0 = l;
                    if (l + s < o.x1) o.x1 = l + s;
                    if (t > o.y0) o.y0 = t;
                    if (t + s < o.y1) o.y1 = t + s;
                }
                n++;
            }
        if (n) o.kind = n == 1 ? 1 : 2, o.side = s;
    }
    if (!o.kind) {
        /* the documented rule: the bounding box, and the vertex inside it */
        o.x0 = o.x1 = P[0].x, o.y0 = o.y1 = P[0].y;
        for (int i = 1; i < 3; i++) {
            if (P[i].x < o.x0) o.x0 = P[i].x;
            if (P[i].x > o.x1) o.x1 = P[i].x;
            if (P[i].y < o.y0) o.y0 = P[i].y;
            if (P[i].y > o.y1) o.y1 = P[i].y;
        }
        for (int i = 0; i < 3; i++)
            if (P[i].x > o.x0 && P[i].x < o.x1 && P[i].y > o.y0 && P[i].y < o.y1)
                o.mid = i;
    }
    return o;
}

static cvt_idx imin(cvt_idx a, cvt_idx b) { return a < b ? a : b; }

/* The tie rule restated with orientations (the library walks the boundary
 * of the region instead). */
static int oracle_tie(const ipt P[3], const cvt_idx I[3], ipt d, cvt_idx id,
                      const oracle_sq *o, int *bad)
{
    int64_t o0 = iorient(P[1], P[2], d), o1 = iorient(P[2], P[0], d),
            o2 = iorient(P[0], P[1], d);
    if (o0 >= 0 && o1 >= 0 && o2 >= 0) return 1;
    if (o->kind == 0) {
        int m = o->mid;
        return imin(id, I[m]) < imin(I[(m + 1) % 3], I[(m + 2) % 3]) ? 1 : -1;
    }
    int64_t ov[3] = {o0, o1, o2};
    int v = -1, n = 0;
    for (int i = 0; i < 3; i++)
        if (ov[i] < 0) v = i, n++;
    if (n != 1) *bad = 1; /* d beyond exactly one edge: it is on the boundary */
    if (v < 0) return 0;
    return imin(id, I[v]) < imin(I[(v + 1) % 3], I[(v + 2) % 3]) ? 1 : -1;
}

static int call(const ipt P[3], const cvt_idx I[3], ipt d, cvt_idx id,
                int64_t scale_exp, cvt_pred_counts *k)
{
    double a[2] = {ldexp((double)P[0].x, (int)scale_exp),
                   ldexp((double)P[0].y, (int)scale_exp)};
    double b[2] = {ldexp((double)P[1].x, (int)scale_exp),
                   ldexp((double)P[1].y, (int)scale_exp)};
    double c[2] = {ldexp((double)P[2].x, (int)scale_exp),
                   ldexp((double)P[2].y, (int)scale_exp)};
    double q[2] = {ldexp((double)d.x, (int)scale_exp),
                   ldexp((double)d.y, (int)scale_exp)};
    return cvt_insquare(a, b, c, q, I[0], I[1], I[2], id, k);
}

static void random_ids(cvt_idx I[4])
{
    do {
        for (int i = 0; i < 4; i++) I[i] = (cvt_idx)rnd_int(0, 7);
    } while (I[0] == I[1] || I[0] == I[2] || I[0] == I[3] || I[1] == I[2] ||
             I[1] == I[3] || I[2] == I[3]);
}

/* All symmetric images of one query that must give the same answer. */
static void check_images(const ipt P[3], const cvt_idx I[3], ipt d,
                         cvt_idx id, int r0)
{
    for (int s = 1; s < 3; s++) { /* cyclic shifts */
        ipt Q[3] = {P[s], P[(s + 1) % 3], P[(s + 2) % 3]};
        cvt_idx J[3] = {I[s], I[(s + 1) % 3], I[(s + 2) % 3]};
        CHECK(call(Q, J, d, id, 0, NULL) == r0);
    }
    { /* quarter-turn (x, y) -> (-y, x) keeps the orientation */
        ipt Q[3], e = {-d.y, d.x};
        for (int i = 0; i < 3; i++) Q[i] = (ipt){-P[i].y, P[i].x};
        CHECK(call(Q, I, e, id, 0, NULL) == r0);
    }
    { /* mirror x -> -x, with the order reversed to stay counter-clockwise */
        ipt Q[3] = {{-P[0].x, P[0].y}, {-P[2].x, P[2].y}, {-P[1].x, P[1].y}};
        cvt_idx J[3] = {I[0], I[2], I[1]};
        ipt e = {-d.x, d.y};
        CHECK(call(Q, J, e, id, 0, NULL) == r0);
    }
    { /* translation by 2^52: coordinates stay exact, but sums of two of
       * them round, so a side like ymax - W must not be formed in floating
       * point (the tie path walks the region's boundary with it) */
        double t = 0x1p52;
        double a[2] = {t + (double)P[0].x, t + (double)P[0].y},
               b[2] = {t + (double)P[1].x, t + (double)P[1].y},
               c[2] = {t + (double)P[2].x, t + (double)P[2].y},
               q[2] = {t + (double)d.x, t + (double)d.y};
        CHECK(cvt_insquare(a, b, c, q, I[0], I[1], I[2], id, NULL) == r0);
    }
    /* exact scalings (into the subnormals and near overflow) */
    static const int64_t ex[] = {-1070, -600, 40, 1000};
    for (int i = 0; i < 4; i++) CHECK(call(P, I, d, id, ex[i], NULL) == r0);
}

/* Compares one triple with the brute force: its circumsquare, then every
 * query point of a window around it. */
static void check_triple(const ipt P0[3], int64_t K, int exhaustive_d,
                         long *n_ties, long *n_kind)
{
    ipt P[3] = {P0[0], P0[1], P0[2]};
    int64_t o = iorient(P[0], P[1], P[2]);
    if (o == 0) return;
    if (o < 0) { ipt t = P[1]; P[1] = P[2]; P[2] = t; }
    oracle_sq sq = brute_square(P);
    n_kind[sq.kind]++;
    if (sq.kind == 0) CHECK(sq.mid >= 0); /* none: a staircase */

    double a[2] = {(double)P[0].x, (double)P[0].y},
           b[2] = {(double)P[1].x, (double)P[1].y},
           c[2] = {(double)P[2].x, (double)P[2].y};
    double cx = -1e300, cy = -1e300, h = -1e300;
    int kind = cvt_linf_circumsquare(a, b, c, &cx, &cy, &h);
    CHECK_MSG(kind == sq.kind, "(%lld,%lld) (%lld,%lld) (%lld,%lld): kind %d, "
              "brute force %d", (long long)P[0].x, (long long)P[0].y,
              (long long)P[1].x, (long long)P[1].y, (long long)P[2].x,
              (long long)P[2].y, kind, sq.kind);
    if (kind && kind == sq.kind) {
        CHECK(h == 0.5 * (double)sq.side);
        CHECK(cx == 0.5 * (double)(sq.x0 + sq.x1));
        CHECK(cy == 0.5 * (double)(sq.y0 + sq.y1));
        const double *V[3] = {a, b, c};
        for (int i = 0; i < 3; i++) /* equidistant, in L-inf */
            CHECK(fmax(fabs(V[i][0] - cx), fabs(V[i][1] - cy)) == h);
    }

    for (int rep = 0; rep < (exhaustive_d ? 1 : 40); rep++) {
        int64_t lo = -2, hi = K + 2;
        int64_t nd = exhaustive_d ? (hi - lo + 1) * (hi - lo + 1) : 1;
        for (int64_t j = 0; j < nd; j++) {
            ipt d;
            if (exhaustive_d) d = (ipt){lo + j % (hi - lo + 1), lo + j / (hi - lo + 1)};
            else d = (ipt){rnd_int(sq.x0 - 1, sq.x1 + 1), rnd_int(sq.y0 - 1, sq.y1 + 1)};
            cvt_idx I[4];
            random_ids(I);
            cvt_pred_counts k = {0};
            int r = call(P, I, d, I[3], 0, &k);
            CHECK(k.insquare == 1);
            int inside = d.x > sq.x0 && d.x < sq.x1 && d.y > sq.y0 && d.y < sq.y1;
            int outside = d.x < sq.x0 || d.x > sq.x1 || d.y < sq.y0 || d.y > sq.y1;
            int want;
            if (inside) want = 1;
            else if (outside) want = -1;
            else {
                int bad = 0;
                want = oracle_tie(P, I, d, I[3], &sq, &bad);
                CHECK(!bad);
                (*n_ties)++;
            }
            CHECK(k.insquare_ties == (uint64_t)(!inside && !outside));
            /* the test without the tie-break: the region's boundary is 0 */
            double q[2] = {(double)d.x, (double)d.y};
            CHECK(cvt_insquare_strict(a, b, c, q) == (inside ? 1 : outside ? -1 : 0));
            CHECK_MSG(r == want, "(%lld,%lld) (%lld,%lld) (%lld,%lld) d (%lld,%lld) "
                      "ids %u %u %u %u: got %d want %d", (long long)P[0].x,
                      (long long)P[0].y, (long long)P[1].x, (long long)P[1].y,
                      (long long)P[2].x, (long long)P[2].y, (long long)d.x,
                      (long long)d.y, I[0], I[1], I[2], I[3], r, want);
            check_images(P, I, d, I[3], r);
        }
    }
}

static void test_brute_grid(void)
{
    /* every triple of a 5 x 5 grid (shared coordinates, staircases, exact
     * |dx| = |dy| ties everywhere), every query point around it */
    const int64_t K = 4;
    ipt G[25];
    for (int i = 0; i < 25; i++) G[i] = (ipt){i % 5, i / 5};
    long ties = 0, kinds[3] = {0, 0, 0};
    for (int i = 0; i < 25; i++)
        for (int j = i + 1; j < 25; j++)
            for (int l = j + 1; l < 25; l++) {
                ipt P[3] = {G[i], G[j], G[l]};
                check_triple(P, K, 1, &ties, kinds);
            }
    CHECK(ties > 10000 && kinds[0] > 100 && kinds[1] > 100 && kinds[2] > 100);
    fprintf(stderr, "  grid: %ld none, %ld unique, %ld sliding, %ld ties\n",
            kinds[0], kinds[1], kinds[2], ties);
}

static void test_brute_random(void)
{
    long ties = 0, kinds[3] = {0, 0, 0};
    for (int it = 0; it < 3000; it++) {
        int64_t K = rnd_int(3, 12);
        ipt P[3];
        for (int i = 0; i < 3; i++) P[i] = (ipt){rnd_int(0, K), rnd_int(0, K)};
        check_triple(P, K, 0, &ties, kinds);
    }
    CHECK(ties > 1000 && kinds[0] > 100 && kinds[1] > 100 && kinds[2] > 100);
}

/* A point of the closed triangle always conflicts. */
static void test_inside_conflicts(void)
{
    long n = 0;
    /* degenerate-rich: every triple of a 6 x 6 grid, every lattice point of
     * the triangle after doubling (so edge midpoints are included) */
    for (int i = 0; i < 36; i++)
        for (int j = 0; j < 36; j++)
            for (int l = 0; l < 36; l++) {
                ipt P[3] = {{2 * (i % 6), 2 * (i / 6)}, {2 * (j % 6), 2 * (j / 6)},
                            {2 * (l % 6), 2 * (l / 6)}};
                if (iorient(P[0], P[1], P[2]) <= 0) continue;
                cvt_idx I[4];
                random_ids(I);
                for (int64_t x = 0; x <= 10; x++)
                    for (int64_t y = 0; y <= 10; y++) {
                        ipt d = {x, y};
                        if (iorient(P[0], P[1], d) < 0 || iorient(P[1], P[2], d) < 0 ||
                            iorient(P[2], P[0], d) < 0)
                            continue;
                        CHECK(call(P, I, d, I[3], 0, NULL) == 1);
                        n++;
                    }
            }
    /* random full-mantissa coordinates in [0, 1): integers below 2^52
     * scaled by 2^-52, orientations in __int128 */
    for (int it = 0; it < 200000; it++) {
        int64_t M = ((int64_t)1 << 52) - 1;
        int64_t X[4], Y[4];
        for (int i = 0; i < 3; i++)
            X[i] = rnd_int(0, M >> 10) << 10, Y[i] = rnd_int(0, M >> 10) << 10;
        if (it % 4 == 1) Y[1] = Y[0];              /* shared y */
        if (it % 4 == 2) X[2] = X[1];              /* shared x */
        if (it % 4 == 3) {                         /* staircase */
            int64_t s[3], t[3];
            for (int p = 0; p < 3; p++)
                s[p] = rnd_int(0, M >> 10) << 10, t[p] = rnd_int(0, M >> 10) << 10;
            for (int p = 0; p < 3; p++) /* sort both: monotone */
                for (int q = p + 1; q < 3; q++) {
                    if (s[q] < s[p]) { int64_t w = s[p]; s[p] = s[q]; s[q] = w; }
                    if (t[q] < t[p]) { int64_t w = t[p]; t[p] = t[q]; t[q] = w; }
                }
            for (int p = 0; p < 3; p++) X[p] = s[p], Y[p] = (it & 8) ? t[p] : (M + 1) - 1024 - t[p];
        }
        __int128 o = (__int128)(X[1] - X[0]) * (Y[2] - Y[0]) -
                     (__int128)(Y[1] - Y[0]) * (X[2] - X[0]);
        if (o == 0) continue;
        if (o < 0) {
            int64_t w = X[1]; X[1] = X[2]; X[2] = w;
            w = Y[1]; Y[1] = Y[2]; Y[2] = w;
        }
        /* d: a point of an edge (coordinates are multiples of 2^10, so the
         * 1024 steps along an edge are exact), or a random interior point */
        if (it & 1) {
            int e = (int)rnd_int(0, 2), f = (e + 1) % 3;
            int64_t j = rnd_int(0, 1024);
            X[3] = X[e] + (X[f] - X[e]) / 1024 * j;
            Y[3] = Y[e] + (Y[f] - Y[e]) / 1024 * j;
        } else {
            double u = cvt_rng_uniform(&rng), v = cvt_rng_uniform(&rng);
            if (u + v > 1) u = 1 - u, v = 1 - v;
            X[3] = (int64_t)((double)X[0] + u * (double)(X[1] - X[0]) + v * (double)(X[2] - X[0]));
            Y[3] = (int64_t)((double)Y[0] + u * (double)(Y[1] - Y[0]) + v * (double)(Y[2] - Y[0]));
        }
        int in = 1;
        for (int p = 0; p < 3; p++) {
            int q = (p + 1) % 3;
            __int128 s = (__int128)(X[q] - X[p]) * (Y[3] - Y[p]) -
                         (__int128)(Y[q] - Y[p]) * (X[3] - X[p]);
            if (s < 0) in = 0;
        }
        if (!in) continue;
        double a[2] = {ldexp((double)X[0], -52), ldexp((double)Y[0], -52)};
        double b[2] = {ldexp((double)X[1], -52), ldexp((double)Y[1], -52)};
        double c[2] = {ldexp((double)X[2], -52), ldexp((double)Y[2], -52)};
        double d[2] = {ldexp((double)X[3], -52), ldexp((double)Y[3], -52)};
        cvt_idx I[4];
        random_ids(I);
        CHECK(cvt_insquare(a, b, c, d, I[0], I[1], I[2], I[3], NULL) == 1);
        n++;
    }
    CHECK(n > 100000);
}

/* Four points in convex position on one square's boundary, each triple's
 * test a tie: exactly one of the two diagonals survives the tests from both
 * sides, so the result does not depend on which point comes last. */
static void test_cosquare_quads(void)
{
    const int64_t M = 4;
    ipt per[16];
    int np = 0;
    for (int64_t x = 0; x < M; x++) per[np++] = (ipt){x, 0};
    for (int64_t y = 0; y < M; y++) per[np++] = (ipt){M, y};
    for (int64_t x = M; x > 0; x--) per[np++] = (ipt){x, M};
    for (int64_t y = M; y > 0; y--) per[np++] = (ipt){0, y};
    long all_ties = 0;
    for (int i = 0; i < np; i++)
        for (int j = i + 1; j < np; j++)
            for (int l = j + 1; l < np; l++)
                for (int m = l + 1; m < np; m++) {
                    ipt Q[4] = {per[i], per[j], per[l], per[m]}; /* CCW */
                    int convex = 1;
                    for (int s = 0; s < 4; s++)
                        if (iorient(Q[s], Q[(s + 1) % 4], Q[(s + 2) % 4]) <= 0)
                            convex = 0;
                    if (!convex) continue;
                    for (int rep = 0; rep < 6; rep++) {
                        cvt_idx I[4];
                        random_ids(I);
                        cvt_pred_counts k = {0};
                        int r[4];
                        for (int s = 0; s < 4; s++) { /* triangle (s, s+1, s+2), opposite s+3 */
                            ipt P[3] = {Q[s], Q[(s + 1) % 4], Q[(s + 2) % 4]};
                            cvt_idx J[3] = {I[s], I[(s + 1) % 4], I[(s + 2) % 4]};
                            r[s] = call(P, J, Q[(s + 3) % 4], I[(s + 3) % 4], 0, &k);
                        }
                        if (k.insquare_ties != 4) continue;
                        all_ties++;
                        /* diagonal Q0-Q2 lives in triangles 0 and 2 */
                        int keep02 = r[0] < 0 && r[2] < 0;
                        int keep13 = r[1] < 0 && r[3] < 0;
                        CHECK(keep02 + keep13 == 1);
                        /* and it is the one through the lowest index */
                        cvt_idx lo02 = imin(I[0], I[2]), lo13 = imin(I[1], I[3]);
                        CHECK(keep02 == (lo02 < lo13));
                    }
                }
    CHECK(all_ties > 100);
}

/* The far side of a unique square, y = ymax - W, is not a double: tests
 * against it must be exact.  Full-mantissa coordinates, d walked by ulps
 * across that line; the wide oracle gives the exact side. */
static void test_far_side_exact(void)
{
    long n_in = 0, n_out = 0;
    for (int it = 0; it < 200000; it++) {
        double scale = ldexp(1.0, (int)rnd_int(-40, 40));
        double x0 = scale * (cvt_rng_uniform(&rng) * 1000.0 - 500.0);
        double W = scale * (0.5 + 0.5 * cvt_rng_uniform(&rng));
        double x1 = x0 + W;
        double ytop = scale * (cvt_rng_uniform(&rng) * 1000.0 - 500.0);
        double ya = ytop - 0.4 * scale * (0.01 + cvt_rng_uniform(&rng));
        double yb = ytop - 0.4 * scale * (0.01 + cvt_rng_uniform(&rng));
        double xm = x0 + W * (0.1 + 0.8 * cvt_rng_uniform(&rng));
        if (!(xm > x0 && xm < x1 && ya < ytop && yb < ytop)) continue;
        /* A, B on the left and right sides, M on the top: CCW A, B, M */
        double A[2] = {x0, ya}, B[2] = {x1, yb}, M[2] = {xm, ytop};
        double dy = ytop - (x1 - x0);
        int steps = (int)rnd_int(-4, 4);
        for (int s = 0; s < abs(steps); s++)
            dy = nextafter(dy, steps > 0 ? INFINITY : -INFINITY);
        double D[2] = {x0 + W * cvt_rng_uniform(&rng), dy};
        if (!(D[0] > x0 && D[0] < x1)) continue;
        int want = wide_sign(dy, ytop, x0, x1); /* sign(dy - (ytop - W)) */
        if (want == 0) continue;                  /* a tie: tested elsewhere */
        if (want > 0) n_in++;
        else n_out++;
        cvt_idx I[4];
        random_ids(I);
        CHECK(cvt_insquare(A, B, M, D, I[0], I[1], I[2], I[3], NULL) == want);
        /* quarter-turn: the far side becomes x = xmax - H */
        double A1[2] = {-A[1], A[0]}, B1[2] = {-B[1], B[0]}, M1[2] = {-M[1], M[0]},
               D1[2] = {-D[1], D[0]};
        CHECK(cvt_insquare(A1, B1, M1, D1, I[0], I[1], I[2], I[3], NULL) == want);
        /* upside down (mirror y, order reversed): M on the bottom */
        double A2[2] = {A[0], -A[1]}, B2[2] = {B[0], -B[1]}, M2[2] = {M[0], -M[1]},
               D2[2] = {D[0], -D[1]};
        CHECK(cvt_insquare(A2, M2, B2, D2, I[0], I[2], I[1], I[3], NULL) == want);
        /* and the other quarter-turn of that */
        double A3[2] = {A2[1], -A2[0]}, B3[2] = {B2[1], -B2[0]},
               M3[2] = {M2[1], -M2[0]}, D3[2] = {D2[1], -D2[0]};
        CHECK(cvt_insquare(A3, M3, B3, D3, I[0], I[2], I[1], I[3], NULL) == want);
    }
    CHECK(n_in > 10000 && n_out > 10000);
}

/* Extents that round to the same double: W = 1 + 2^-54 > H = 1.  The
 * square hangs 2^-54 below B, and a point exactly on its far side is a tie
 * decided by the arc rule: d on the arc A -> B, across from M. */
static void test_rounded_extents(void)
{
    const double e = 0x1p-54;
    double A[2] = {-e, 0.0}, B[2] = {1.0, 0.5}, M[2] = {0.5, 1.0};
    double D[2] = {0.25, -e}, below[2] = {0.25, -2 * e}, above[2] = {0.25, -0.5 * e};
    double cx, cy, h;
    CHECK(cvt_linf_circumsquare(A, B, M, &cx, &cy, &h) == 1);
    CHECK(fabs(cx - 0.5) <= 0x1p-52 && fabs(cy - 0.5) <= 0x1p-52 &&
          fabs(h - 0.5) <= 0x1p-52);
    for (cvt_idx p = 0; p < 24; p++) { /* every order of four indices */
        cvt_idx I[4] = {0, 1, 2, 3};
        for (int i = 0, q = (int)p; i < 4; i++) { /* p-th permutation */
            int j = i + q % (4 - i);
            q /= 4 - i;
            cvt_idx t = I[i]; I[i] = I[j]; I[j] = t;
        }
        cvt_pred_counts k = {0};
        int want = imin(I[3], I[2]) < imin(I[0], I[1]) ? 1 : -1;
        CHECK(cvt_insquare(A, B, M, D, I[0], I[1], I[2], I[3], &k) == want);
        CHECK(cvt_insquare(B, M, A, D, I[1], I[2], I[0], I[3], &k) == want);
        CHECK(k.insquare_ties == 2);
        CHECK(cvt_insquare(A, B, M, below, I[0], I[1], I[2], I[3], NULL) == -1);
        CHECK(cvt_insquare(A, B, M, above, I[0], I[1], I[2], I[3], NULL) == 1);
    }
}

static void test_counts_and_speed(void)
{
    cvt_pred_counts k = {0};
    const int n = 1 << 12;
    double *xy = malloc(sizeof(double) * 2 * n);
    if (!xy) { CHECK(0); return; }
    for (int i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&rng);
    long calls = 0, hits = 0;
    double t0 = cvt_now();
    for (int rep = 0; rep < 500; rep++)
        for (int i = 0; i + 3 < n; i += 3) {
            const double *a = xy + 2 * i, *b = xy + 2 * i + 2, *c = xy + 2 * i + 4,
                         *d = xy + 2 * ((i * 7 + rep) % n);
            /* the library only ever sees counter-clockwise triangles */
            double o = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            hits += o > 0 ? cvt_insquare(a, b, c, d, 0, 1, 2, 3, &k) > 0
                          : cvt_insquare(a, c, b, d, 0, 2, 1, 3, &k) > 0;
            calls++;
        }
    double t = cvt_now() - t0;
    CHECK(k.insquare == (uint64_t)calls);
    fprintf(stderr, "  %.1f ns (wall) per cvt_insquare (%ld calls, %ld conflicts, %llu ties)\n",
            1e9 * t / (double)calls, calls, hits, (unsigned long long)k.insquare_ties);
    free(xy);
}

int main(void)
{
    cvt_rng_seed(&rng, 20240611);
    RUN(test_cmp_diff_int128);
    RUN(test_cmp_diff_wide);
    RUN(test_brute_grid);
    RUN(test_brute_random);
    RUN(test_inside_conflicts);
    RUN(test_cosquare_quads);
    RUN(test_far_side_exact);
    RUN(test_rounded_extents);
    RUN(test_counts_and_speed);
    return harness_summary("test_pred_linf");
}
