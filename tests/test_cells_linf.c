/* L-infinity specific tests of cvt_cells (cvt_cells_linf.c):
 * - the bisector and dominance regions against brute-force distances on
 *   random and aligned pairs (aligned pairs follow the L2-line tie rule);
 * - generators on a grid (what an L-inf Lloyd run converges to): every cell
 *   is exactly the grid's square, area 1/N to 1e-12;
 * - what the L-infinity triangulation guarantees: every interior edge
 *   whose quadrilateral is strictly convex is locally L-inf Delaunay
 *   (exact in-square test) unless neither diagonal can be
 *   (test_dt_local_delaunay);
 * - the global brute-force empty-square test: every finite triangle with a
 *   unique circumsquare has no other point strictly inside it, a sliding one
 *   none strictly inside the rectangle common to its squares, triangles
 *   touching the hull included (such a triangle may fill a pocket that the
 *   L-inf Delaunay graph leaves along the hull and then hold a point
 *   whatever the triangulation; no fixture has one).
 *   Local flips alone do not give that in L-inf (no lifting): the fixtures
 *   "shifted grid", "shared coordinates", "random 3000" and "integer
 *   points" each had triangles holding a point until the triangulation
 *   gained its global pass (cvt_dt.c, linf_global).  The cells do not rely
 *   on it (cvt_cells_linf.c certifies each cell by itself). */
#include "cvt_cells.h"
#include "cvt_pred.h"
#include "harness.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "cvt_clip.h"
#include "cvt_density.h"
#include "cvt_lloyd.h"

/* From cvt_cells_linf.c and cvt_pred_linf.c, until a header carries them. */
int cvt_cells_linf_dominates(const double *a, const double *b, const double *y);
int cvt_cells_linf_bisector(const double *a, const double *b, double *px, double *py,
                            double *dir);
int cvt_linf_circumsquare(const double *a, const double *b, const double *c,
                          double *cx, double *cy, double *half);
cvt_status cvt_cells_linf_certified(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                                    unsigned char *good);

static double linf(double dx, double dy)
{
    dx = fabs(dx), dy = fabs(dy);
    return dx > dy ? dx : dy;
}

/* Dominance regions and bisector polylines against brute force. */
static void test_bisector(void)
{
    cvt_rng r;
    cvt_rng_seed(&r, 21);
    size_t bad_dom = 0, bad_eq = 0, checked = 0;
    for (int it = 0; it < 4000; it++) {
        double a[2], b[2];
        if (it % 4 == 3) { /* integer coordinates: exact diagonal and aligned pairs */
            a[0] = (double)(cvt_rng_next(&r) % 5), a[1] = (double)(cvt_rng_next(&r) % 5);
            b[0] = (double)(cvt_rng_next(&r) % 5), b[1] = (double)(cvt_rng_next(&r) % 5);
            if (a[0] == b[0] && a[1] == b[1]) continue;
        } else {
            a[0] = cvt_rng_uniform(&r), a[1] = cvt_rng_uniform(&r);
            b[0] = cvt_rng_uniform(&r), b[1] = cvt_rng_uniform(&r);
            if (it % 4 == 1) b[0] = a[0];
            if (it % 4 == 2) b[1] = a[1];
        }
        int aligned = a[0] == b[0] || a[1] == b[1];
        double sc = linf(b[0] - a[0], b[1] - a[1]);
        for (int q = 0; q < 60; q++) {
            double y[2] = {a[0] + sc * (6 * cvt_rng_uniform(&r) - 3),
                           a[1] + sc * (6 * cvt_rng_uniform(&r) - 3)};
            double da = linf(y[0] - a[0], y[1] - a[1]), db = linf(y[0] - b[0], y[1] - b[1]);
            int want;
            if (fabs(da - db) > 1e-12 * sc) {
                want = da < db;
            } else if (aligned) {
                double ea = hypot(y[0] - a[0], y[1] - a[1]), eb = hypot(y[0] - b[0], y[1] - b[1]);
                if (fabs(ea - eb) <= 1e-12 * sc) continue;
                want = ea < eb; /* the tie rule: the L2 line */
            } else {
                continue;
            }
            checked++;
            if (cvt_cells_linf_dominates(a, b, y) != want) bad_dom++;
            if (cvt_cells_linf_dominates(b, a, y) == want) bad_dom++;
        }
        /* points of the polyline: bends, and along the rays / the line */
        double px[2], py[2], dir[2];
        int nb = cvt_cells_linf_bisector(a, b, px, py, dir);
        double pts[8][2];
        int np = 0;
        if (nb == 0) {
            for (int s = -2; s <= 2; s++, np++)
                pts[np][0] = px[0] + s * sc * dir[0], pts[np][1] = py[0] + s * sc * dir[1];
        } else {
            pts[np][0] = px[0], pts[np][1] = py[0], np++;
            pts[np][0] = px[1], pts[np][1] = py[1], np++;
            pts[np][0] = 0.5 * (px[0] + px[1]), pts[np][1] = 0.5 * (py[0] + py[1]), np++;
            pts[np][0] = px[0] - 2 * sc * dir[0], pts[np][1] = py[0] - 2 * sc * dir[1], np++;
            pts[np][0] = px[1] + 2 * sc * dir[0], pts[np][1] = py[1] + 2 * sc * dir[1], np++;
            /* the rays are 45 degrees, the middle piece axis-parallel */
            CHECK_NEAR(fabs(dir[0]), sqrt(0.5), 1e-15);
            CHECK(px[0] == px[1] || py[0] == py[1]);
        }
        for (int k = 0; k < np; k++) {
            double da = linf(pts[k][0] - a[0], pts[k][1] - a[1]);
            double db = linf(pts[k][0] - b[0], pts[k][1] - b[1]);
            if (fabs(da - db) > 1e-12 * (sc + da)) bad_eq++;
            if (aligned) {
                double ea = hypot(pts[k][0] - a[0], pts[k][1] - a[1]);
                double eb = hypot(pts[k][0] - b[0], pts[k][1] - b[1]);
                if (fabs(ea - eb) > 1e-12 * (sc + ea)) bad_eq++;
            }
        }
    }
    CHECK_MSG(bad_dom == 0, "%zu of %zu samples on the wrong side", bad_dom, checked);
    CHECK_MSG(bad_eq == 0, "%zu polyline points not equidistant", bad_eq);
    CHECK(checked > 100000);
}

/* Grid generators: the cells are the grid's squares. */
static void grid_case(size_t mx, size_t my, double x0, double y0, double x1, double y1)
{
    size_t n = mx * my;
    double *xy = malloc(2 * n * sizeof *xy);
    double hx = (x1 - x0) / (double)mx, hy = (y1 - y0) / (double)my;
    /* a shuffled order, so that grid order and input order differ */
    for (size_t k = 0; k < n; k++) {
        size_t i = (k * 7919) % n;
        xy[2 * k] = x0 + hx * (0.5 + (double)(i % mx));
        xy[2 * k + 1] = y0 + hy * (0.5 + (double)(i / mx));
    }
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, x0, y0, x1, y1));
    cvt_dt dt;
    cvt_cells c;
    cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
    cvt_cells_init(&c, NULL);
    CHECK_OK(cvt_dt_build(&dt, xy, n));
    CHECK_OK(cvt_cells_build(&dt, &dom, &c));
    size_t bad_area = 0, bad_box = 0;
    double area = dom.area / (double)n;
    for (size_t i = 0; i < n && c.n == n; i++) {
        size_t k0 = c.start[i], k = c.start[i + 1] - k0;
        double a = 0;
        for (size_t q = 0; q < k; q++) {
            size_t r = (q + 1) % k;
            a += c.vx[k0 + q] * c.vy[k0 + r] - c.vx[k0 + r] * c.vy[k0 + q];
            if (fabs(fabs(c.vx[k0 + q] - xy[2 * i]) - 0.5 * hx) > 1e-12 &&
                fabs(fabs(c.vy[k0 + q] - xy[2 * i + 1]) - 0.5 * hy) > 1e-12)
                bad_box++; /* a vertex not on the square's boundary */
            if (fabs(c.vx[k0 + q] - xy[2 * i]) > 0.5 * hx + 1e-12 ||
                fabs(c.vy[k0 + q] - xy[2 * i + 1]) > 0.5 * hy + 1e-12)
                bad_box++;
        }
        if (fabs(0.5 * a - area) > 1e-12 * dom.area) bad_area++;
    }
    CHECK_MSG(bad_area == 0, "%zux%zu grid: %zu cells of the wrong area", mx, my, bad_area);
    CHECK_MSG(bad_box == 0, "%zux%zu grid: %zu vertices off their square", mx, my, bad_box);
    cvt_cells_free(&c);
    cvt_dt_free(&dt);
    cvt_domain_free(&dom);
    free(xy);
}

static void test_grid(void)
{
    grid_case(8, 8, 0, 0, 1, 1);
    grid_case(13, 13, 0, 0, 1, 1);
    grid_case(40, 40, 0, 0, 1, 1);
    /* a flat box with a non-square grid: cells are rectangles, split by
     * the L2 lines of the aligned neighbours */
    grid_case(16, 2, -3, 2, 5, 3);
}

/* Brute-force empty-square check of every finite triangle; returns the
 * number of failures and prints the first. */
/* Finite triangles of dt (made for xy) that hold a point strictly inside
 * their circumsquare, by brute force; the first one is printed. */
static size_t holding_triangles(const cvt_dt *dtp, const char *name, const double *xy,
                                size_t n)
{
    const cvt_dt *d = dtp;
    cvt_status s = CVT_OK;
    size_t bad = 0;
    for (size_t t = 0; s == CVT_OK && t < d->n_tri; t++) {
        const cvt_idx *v = d->tri_v + 3 * t;
        const double *a = xy + 2 * (size_t)v[0], *b = xy + 2 * (size_t)v[1],
                     *p = xy + 2 * (size_t)v[2];
        double cx, cy, h, lx, ly;
        int kind = cvt_linf_circumsquare(a, b, p, &cx, &cy, &h);
        if (kind == 0) continue;
        if (kind == 1) {
            lx = ly = h;
        } else { /* sliding: the common rectangle, the bounding box */
            lx = 0.5 * (fmax(fmax(a[0], b[0]), p[0]) - fmin(fmin(a[0], b[0]), p[0]));
            ly = 0.5 * (fmax(fmax(a[1], b[1]), p[1]) - fmin(fmin(a[1], b[1]), p[1]));
        }
        for (size_t i = 0; i < n; i++) {
            if (i == v[0] || i == v[1] || i == v[2] || d->dup_of[i] != i) continue;
            double tol = 1e-12 * (h + 1);
            if (fabs(xy[2 * i] - cx) < lx - tol && fabs(xy[2 * i + 1] - cy) < ly - tol) {
                if (bad++ == 0)
                    fprintf(stderr, "  %s: triangle (%u %u %u) = (%.17g, %.17g) (%.17g, %.17g) "
                            "(%.17g, %.17g), square centre (%.17g, %.17g) half %.17g, holds "
                            "point %zu (%.17g, %.17g)\n", name, v[0], v[1], v[2], a[0], a[1],
                            b[0], b[1], p[0], p[1], cx, cy, h, i, xy[2 * i], xy[2 * i + 1]);
                break;
            }
        }
    }
    return bad;
}

static size_t empty_squares(const char *name, const double *xy, size_t n)
{
    cvt_dt dt;
    cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
    cvt_status s = cvt_dt_build(&dt, xy, n);
    CHECK_MSG(s == CVT_OK, "%s: %s", name, cvt_status_str(s));
    size_t bad = s == CVT_OK ? holding_triangles(&dt, name, xy, n) : 0;
    if (s == CVT_OK) {
        /* the library's own search (cvt_dt_check_squares) agrees */
        size_t held, on_hull;
        char why[160];
        CHECK_OK(cvt_dt_check_squares(&dt, &held, &on_hull, why, sizeof why));
        CHECK_MSG(held == bad && on_hull <= held, "%s: cvt_dt_check_squares finds %zu triangles "
                  "holding a point (%zu on the hull), the brute force %zu (%s)", name, held,
                  on_hull, bad, why);
    }
    cvt_dt_free(&dt);
    return bad;
}

/* The fixtures of the triangulation tests: random points, an integer grid,
 * a grid with one row shifted by half a step, points on a few vertical
 * lines (shared x), and points sharing x and some sharing y. */
typedef struct fixture {
    char name[48];
    size_t n;
    double *xy;
} fixture;

static size_t make_fixtures(fixture *f)
{
    cvt_rng r;
    size_t k = 0;
    for (uint64_t seed = 1; seed <= 5; seed++, k++) {
        size_t n = seed <= 2 ? 30 : seed <= 4 ? 200 : 2000;
        f[k].n = n, f[k].xy = malloc(2 * n * sizeof(double));
        cvt_rng_seed(&r, seed);
        for (size_t i = 0; i < 2 * n; i++) f[k].xy[i] = cvt_rng_uniform(&r);
        snprintf(f[k].name, sizeof f[k].name, "random %zu seed %d", n, (int)seed);
    }
    size_t n = 144;
    f[k].n = n, f[k].xy = malloc(2 * n * sizeof(double));
    for (size_t i = 0; i < n; i++) f[k].xy[2 * i] = (double)(i % 12), f[k].xy[2 * i + 1] = (double)(i / 12);
    snprintf(f[k].name, sizeof f[k].name, "grid 12x12");
    k++;
    n = 36;
    f[k].n = n, f[k].xy = malloc(2 * n * sizeof(double));
    for (size_t i = 0; i < n; i++) {
        f[k].xy[2 * i] = (double)(i % 6) + ((i / 6) == 2 ? 0.5 : 0.0);
        f[k].xy[2 * i + 1] = (double)(i / 6);
    }
    snprintf(f[k].name, sizeof f[k].name, "shifted grid 6x6");
    k++;
    f[k].n = n, f[k].xy = malloc(2 * n * sizeof(double));
    cvt_rng_seed(&r, 9);
    for (size_t i = 0; i < n; i++) {
        f[k].xy[2 * i] = (double)(cvt_rng_next(&r) % 7);
        f[k].xy[2 * i + 1] = cvt_rng_uniform(&r) * 7;
    }
    snprintf(f[k].name, sizeof f[k].name, "shared x");
    k++;
    n = 200;
    f[k].n = n, f[k].xy = malloc(2 * n * sizeof(double));
    cvt_rng_seed(&r, 6);
    for (size_t i = 0; i < n; i++) {
        f[k].xy[2 * i] = 0.05 + 0.1 * (double)(int)(cvt_rng_uniform(&r) * 10);
        f[k].xy[2 * i + 1] = cvt_rng_uniform(&r);
        if (i % 3 == 0) f[k].xy[2 * i + 1] = 0.05 + 0.1 * (double)(int)(f[k].xy[2 * i + 1] * 10);
    }
    snprintf(f[k].name, sizeof f[k].name, "shared coordinates");
    k++;
    /* larger sets, where local flips alone stopped short of empty squares:
     * uniform points, and integer points with repeats */
    n = 3000;
    f[k].n = n, f[k].xy = malloc(2 * n * sizeof(double));
    cvt_rng_seed(&r, 130);
    for (size_t i = 0; i < 2 * n; i++) f[k].xy[i] = cvt_rng_uniform(&r);
    snprintf(f[k].name, sizeof f[k].name, "random %zu seed 130", n);
    k++;
    n = 1000;
    f[k].n = n, f[k].xy = malloc(2 * n * sizeof(double));
    cvt_rng_seed(&r, 33);
    for (size_t i = 0; i < 2 * n; i++) f[k].xy[i] = (double)(cvt_rng_next(&r) % 31);
    snprintf(f[k].name, sizeof f[k].name, "integer points 31x31");
    k++;
    return k;
}

enum { MAX_FIXTURES = 16 };

/* Local L-inf Delaunayness where a flip can give it: for every interior
 * edge (finite triangles on both sides) whose quadrilateral a, b, d, c is
 * strictly convex, the vertex d opposite the edge must not conflict with
 * the triangle (a, b, c) (cvt_insquare > 0, the test the flips of cvt_dt
 * use), unless the other diagonal conflicts too: the in-square test is not
 * a lifting, and a convex quadrilateral can have both diagonals in
 * conflict, where no choice is locally Delaunay (those are counted and
 * printed).  Exact predicates, with the caller's indices as tie-breaks. */
static void test_dt_local_delaunay(void)
{
    fixture f[MAX_FIXTURES];
    size_t nf = make_fixtures(f);
    for (size_t k = 0; k < nf; k++) {
        cvt_dt dt;
        cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
        cvt_status s = cvt_dt_build(&dt, f[k].xy, f[k].n);
        CHECK_MSG(s == CVT_OK, "%s: %s", f[k].name, cvt_status_str(s));
        size_t bad = 0, convex = 0, both = 0;
        for (size_t t = 0; s == CVT_OK && t < dt.n_tri; t++) {
            const cvt_idx *v = dt.tri_v + 3 * t;
            for (int i = 0; i < 3; i++) {
                cvt_idx nb = dt.tri_adj[3 * t + (size_t)i];
                if ((size_t)nb >= dt.n_tri) continue;
                const cvt_idx *w = dt.tri_v + 3 * (size_t)nb;
                int e = dt.tri_adj[3 * (size_t)nb] == t ? 0 : dt.tri_adj[3 * (size_t)nb + 1] == t ? 1 : 2;
                cvt_idx d = w[e];
                const double *pa = f[k].xy + 2 * (size_t)v[i];
                const double *pb = f[k].xy + 2 * (size_t)v[(i + 1) % 3];
                const double *pc = f[k].xy + 2 * (size_t)v[(i + 2) % 3];
                const double *pd = f[k].xy + 2 * (size_t)d;
                if (cvt_orient2d(pa, pb, pd, NULL) <= 0 || cvt_orient2d(pa, pd, pc, NULL) <= 0)
                    continue;
                convex++;
                if (cvt_insquare(f[k].xy + 2 * (size_t)v[0], f[k].xy + 2 * (size_t)v[1],
                                 f[k].xy + 2 * (size_t)v[2], pd, v[0], v[1], v[2], d, NULL) <= 0)
                    continue;
                /* the other diagonal: triangles (a, b, d) and (a, d, c) */
                cvt_idx ia = v[i], ib = v[(i + 1) % 3], ic = v[(i + 2) % 3];
                if (cvt_insquare(pa, pb, pd, pc, ia, ib, d, ic, NULL) > 0 ||
                    cvt_insquare(pa, pd, pc, pb, ia, d, ic, ib, NULL) > 0) {
                    both++;
                    continue;
                }
                if (bad++ == 0)
                    fprintf(stderr, "  %s: triangle (%u %u %u), vertex %u across a convex edge "
                            "lies in its circumsquare, and the flip would clear it\n", f[k].name,
                            v[0], v[1], v[2], d);
            }
        }
        CHECK_MSG(bad == 0, "%s: %zu of %zu convex interior edges in conflict that a flip "
                  "would clear", f[k].name, bad, convex);
        if (both)
            fprintf(stderr, "  %s: %zu of %zu convex interior edges in conflict with both "
                    "diagonals (no flip can clear them)\n", f[k].name, both, convex);
        CHECK_MSG(s != CVT_OK || convex > 0, "%s: no convex interior edge", f[k].name);
        cvt_dt_free(&dt);
        free(f[k].xy);
    }
}

/* The global empty-square property on every fixture (see the opening
 * comment); the count is printed per fixture. */
static void test_dt_empty_square(void)
{
    fixture f[MAX_FIXTURES];
    size_t nf = make_fixtures(f);
    size_t total = 0, holding = 0;
    char worst[96] = "";
    for (size_t k = 0; k < nf; k++) {
        size_t bad = empty_squares(f[k].name, f[k].xy, f[k].n);
        fprintf(stderr, "  %s: %zu triangles hold a point in their circumsquare\n", f[k].name, bad);
        if (bad) {
            holding++;
            if (!worst[0]) snprintf(worst, sizeof worst, "%.48s: %zu", f[k].name, bad);
        }
        total += bad;
        free(f[k].xy);
    }
    CHECK_MSG(total == 0, "the L-inf triangulation is not globally empty-square: %zu "
              "triangles in %zu of %zu fixtures hold a point (first: %s)", total, holding, nf,
              worst);
}

/* Rebuilds after moves (what every L-inf Lloyd iteration does): the
 * repaired triangulation is valid (cvt_dt_check) and as empty-square as a
 * build, on every fixture, most rounds are done by flips rather than a
 * re-insertion, and two structures given the same sequence agree triangle
 * for triangle.  Moves: every point by up to 2% of the mean spacing, or
 * (tie-heavy fixtures stay tie-heavy) a third of them by a whole step. */
static void test_dt_rebuild_empty_square(void)
{
    fixture f[MAX_FIXTURES];
    size_t nf = make_fixtures(f);
    size_t total = 0, rounds = 0, by_flips = 0;
    for (size_t k = 0; k < nf; k++) {
        size_t n = f[k].n;
        double lo = f[k].xy[0], hi = f[k].xy[0];
        for (size_t i = 0; i < 2 * n; i++) lo = fmin(lo, f[k].xy[i]), hi = fmax(hi, f[k].xy[i]);
        double spacing = (hi - lo) / sqrt((double)n);
        int integer = f[k].xy[0] == floor(f[k].xy[0]) && f[k].xy[1] == floor(f[k].xy[1]) &&
                      hi - lo >= 5;
        cvt_dt dt[2];
        for (int r = 0; r < 2; r++) {
            cvt_dt_init(&dt[r], CVT_NORM_LINF, NULL);
            CHECK_OK(cvt_dt_build(&dt[r], f[k].xy, n));
        }
        cvt_rng rng;
        cvt_rng_seed(&rng, 17 + k);
        for (int round = 0; round < 4; round++) {
            for (size_t i = 0; i < n; i++) {
                if (integer) {
                    if (cvt_rng_next(&rng) % 3 == 0)
                        f[k].xy[2 * i + (cvt_rng_next(&rng) & 1)] += 1.0;
                } else {
                    f[k].xy[2 * i] += 0.02 * spacing * (cvt_rng_uniform(&rng) - 0.5);
                    f[k].xy[2 * i + 1] += 0.02 * spacing * (cvt_rng_uniform(&rng) - 0.5);
                }
            }
            for (int r = 0; r < 2; r++) CHECK_OK(cvt_dt_rebuild(&dt[r], f[k].xy));
            char why[256];
            cvt_status s = cvt_dt_check(&dt[0], why, sizeof why);
            CHECK_MSG(s == CVT_OK, "%s round %d: %s", f[k].name, round, why);
            CHECK_MSG(dt[0].n_tri == dt[1].n_tri &&
                          memcmp(dt[0].tri_v, dt[1].tri_v,
                                 3 * (dt[0].n_tri + dt[0].n_ghost) * sizeof(cvt_idx)) == 0,
                      "%s round %d: the same rebuilds differ", f[k].name, round);
            total += holding_triangles(&dt[0], f[k].name, f[k].xy, n);
            rounds++;
            by_flips += dt[0].stats.repaired != 0;
        }
        for (int r = 0; r < 2; r++) cvt_dt_free(&dt[r]);
        free(f[k].xy);
    }
    fprintf(stderr, "  %zu rebuilds, %zu by flips; %zu triangles hold a point\n", rounds,
            by_flips, total);
    CHECK_MSG(total == 0, "rebuilt L-inf triangulations: %zu triangles hold a point", total);
    CHECK_MSG(2 * by_flips > rounds, "only %zu of %zu rebuilds by flips", by_flips, rounds);
}


/* Crossing-number test of (px, py) against the polygon x, y [0, n). */
static int in_cell(const double *x, const double *y, size_t n, double px, double py)
{
    int in = 0;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
        if ((y[i] > py) != (y[j] > py)) {
            double xc = x[j] + (py - y[j]) * (x[i] - x[j]) / (y[i] - y[j]);
            if (px < xc) in = !in;
        }
    }
    return in;
}

/* The box of the n points xy grown by a tenth of its larger side, into
 * dom (initialised here). */
static void padded_box(const double *xy, size_t n, cvt_domain *dom)
{
    double x0 = xy[0], x1 = xy[0], y0 = xy[1], y1 = xy[1];
    for (size_t i = 0; i < n; i++) {
        x0 = fmin(x0, xy[2 * i]), x1 = fmax(x1, xy[2 * i]);
        y0 = fmin(y0, xy[2 * i + 1]), y1 = fmax(y1, xy[2 * i + 1]);
    }
    double pad = 0.1 * fmax(x1 - x0, y1 - y0);
    cvt_domain_init(dom, NULL);
    CHECK_OK(cvt_domain_box(dom, x0 - pad, y0 - pad, x1 + pad, y1 + pad));
}

/* n random points in the unit square, the first 400 of them replaced by a
 * 20 x 20 lattice in its lower left corner (ties there, none elsewhere). */
static void lattice_patch_points(double *xy, size_t n, cvt_rng *r)
{
    for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(r);
    for (size_t i = 0; i < 400 && i < n; i++)
        xy[2 * i] = 0.01 * (double)(i % 20), xy[2 * i + 1] = 0.01 * (double)(i / 20);
}

/* n points (i, pi(i)) for a random permutation pi of 0 .. n - 1: integer
 * points, no two sharing a coordinate. */
static void permutation_points(double *xy, size_t n, cvt_rng *r)
{
    size_t *perm = malloc(n * sizeof *perm);
    for (size_t i = 0; i < n; i++) perm[i] = i;
    for (size_t i = n - 1; i > 0; i--) {
        size_t j = (size_t)(cvt_rng_next(r) % (i + 1)), q = perm[i];
        perm[i] = perm[j], perm[j] = q;
    }
    for (size_t i = 0; i < n; i++) xy[2 * i] = (double)i, xy[2 * i + 1] = (double)perm[i];
    free(perm);
}

/* The L-inf cells of xy (n points, in dom) from the triangulation dt,
 * whatever its norm: a valid triangulation is all the construction needs
 * (cvt_cells_linf.c), though only an L-inf Delaunay one lets most cells
 * take the fast dual path. */
static cvt_status linf_cells_of(cvt_dt *dt, const cvt_domain *dom, cvt_cells *c)
{
    cvt_norm norm = dt->norm;
    dt->norm = CVT_NORM_LINF;
    cvt_status s = cvt_cells_build(dt, dom, c);
    dt->norm = norm;
    return s;
}

/* The same diagram however it is reached.  On every fixture, and on
 * random points far from the origin (a domain of side 1 at 1000, where
 * absolute coordinates carry 10 bits less than the relative ones the
 * cells are computed in), the L-inf cells made from the L2 Delaunay
 * triangulation, whose triangles' L-inf squares often hold other
 * generators (so the fast path must turn those cells away and the
 * certificate cut them), have the areas of the cells made from the L-inf
 * triangulation (to 1e-12 of the domain's area each), and pass the
 * nearest-generator oracle.  Then the same points numbered along rows
 * (the cells are then walked in generator order and written in place)
 * give every generator the area it has in a random numbering.  The
 * fixtures end with generators after L-inf Lloyd steps. */
static void test_cells_any_triangulation(void)
{
    fixture f[MAX_FIXTURES];
    size_t nf = make_fixtures(f);
    {
        size_t n = 500;
        f[nf].n = n, f[nf].xy = malloc(2 * n * sizeof(double));
        cvt_rng r;
        cvt_rng_seed(&r, 77);
        for (size_t i = 0; i < 2 * n; i++) f[nf].xy[i] = 1000.0 + cvt_rng_uniform(&r);
        snprintf(f[nf].name, sizeof f[nf].name, "random %zu at 1000", n);
        nf++;
    }
    {
        size_t n = 3000;
        f[nf].n = n, f[nf].xy = malloc(2 * n * sizeof(double));
        cvt_rng r;
        cvt_rng_seed(&r, 79);
        lattice_patch_points(f[nf].xy, n, &r);
        snprintf(f[nf].name, sizeof f[nf].name, "random %zu with a lattice patch", n);
        nf++;
    }
    /* generators after L-inf Lloyd iterations (uniform density, and the
     * graded "cross" size field): four on one square are common there, the
     * fans the fast path makes by the other diagonal (flip_cell) */
    for (int field = 0; field < 2; field++) {
        size_t n = 2000;
        cvt_domain unit;
        cvt_domain_init(&unit, NULL);
        CHECK_OK(cvt_domain_box(&unit, 0, 0, 1, 1));
        cvt_density *rho = NULL;
        cvt_density_error derr;
        CHECK_OK(cvt_density_new(field ? "cross" : "uniform",
                                 field ? CVT_FIELD_SIZE : CVT_FIELD_DENSITY, NULL, &rho, &derr));
        double *xy = NULL;
        CHECK_OK(cvt_lloyd_sample(&unit, rho, n, 1, NULL, &xy));
        cvt_params p = cvt_params_default();
        p.norm = CVT_NORM_LINF, p.iters = 8, p.centroids = CVT_CENTROIDS_SERIAL;
        cvt_lloyd *L = NULL;
        char why[256];
        CHECK_OK(cvt_lloyd_new(&p, &unit, rho, xy, n, &L, why, sizeof why));
        for (int k = 0; k < 8; k++) {
            cvt_iter_info info;
            CHECK_OK(cvt_lloyd_step(L, &info));
        }
        size_t m = 0;
        const double *pts = cvt_lloyd_points(L, &m);
        f[nf].n = m, f[nf].xy = malloc(2 * m * sizeof(double));
        memcpy(f[nf].xy, pts, 2 * m * sizeof(double));
        snprintf(f[nf].name, sizeof f[nf].name, "%zu after 8 L-inf Lloyd steps, %s", m,
                 field ? "cross" : "uniform");
        nf++;
        cvt_lloyd_delete(L);
        free(xy);
        cvt_density_delete(rho);
        cvt_domain_free(&unit);
    }
    for (size_t k = 0; k < nf; k++) {
        size_t n = f[k].n;
        const double *xy = f[k].xy;
        cvt_domain dom;
        padded_box(xy, n, &dom);
        cvt_dt dl, d2;
        cvt_cells cl, c2;
        cvt_dt_init(&dl, CVT_NORM_LINF, NULL);
        cvt_dt_init(&d2, CVT_NORM_L2, NULL);
        cvt_cells_init(&cl, NULL);
        cvt_cells_init(&c2, NULL);
        CHECK_OK(cvt_dt_build(&dl, xy, n));
        CHECK_OK(cvt_dt_build(&d2, xy, n));
        cvt_status s = cvt_cells_build(&dl, &dom, &cl);
        CHECK_MSG(s == CVT_OK, "%s: L-inf cells: %s", f[k].name, cvt_status_str(s));
        cvt_status s2 = linf_cells_of(&d2, &dom, &c2);
        CHECK_MSG(s2 == CVT_OK, "%s: L-inf cells of the L2 triangulation: %s", f[k].name,
                  cvt_status_str(s2));
        if (s == CVT_OK && s2 == CVT_OK) {
            size_t bad = 0;
            for (size_t i = 0; i < n; i++) {
                size_t a0 = cl.start[i], an = cl.start[i + 1] - a0;
                size_t b0 = c2.start[i], bn = c2.start[i + 1] - b0;
                double aa = an ? cvt_clip_area(cl.vx + a0, cl.vy + a0, an) : 0.0;
                double ab = bn ? cvt_clip_area(c2.vx + b0, c2.vy + b0, bn) : 0.0;
                if (!(fabs(aa - ab) <= 1e-12 * dom.area) && bad++ < 3)
                    fprintf(stderr, "  %s: cell %zu has area %.17g from the L-inf "
                            "triangulation, %.17g from the L2 one\n", f[k].name, i, aa, ab);
            }
            CHECK_MSG(bad == 0, "%s: %zu cells differ between the two triangulations",
                      f[k].name, bad);
            /* the oracle on the cells of the L2 triangulation */
            cvt_rng r;
            cvt_rng_seed(&r, 1000 + k);
            double diam = fmax(dom.xmax - dom.xmin, dom.ymax - dom.ymin);
            size_t wrong = 0, checked = 0;
            for (size_t q = 0; q < 20000; q++) {
                double px = dom.xmin + (dom.xmax - dom.xmin) * cvt_rng_uniform(&r);
                double py = dom.ymin + (dom.ymax - dom.ymin) * cvt_rng_uniform(&r);
                size_t best = 0;
                double bd = INFINITY, second = INFINITY;
                for (size_t i = 0; i < n; i++) {
                    if (d2.dup_of[i] != i) continue;
                    double d = linf(px - xy[2 * i], py - xy[2 * i + 1]);
                    if (d < bd) second = bd, bd = d, best = i;
                    else if (d < second) second = d;
                }
                if (second - bd <= 1e-9 * diam) continue;
                size_t b0 = c2.start[best], bn = c2.start[best + 1] - b0;
                checked++;
                if (!in_cell(c2.vx + b0, c2.vy + b0, bn, px, py) && wrong++ < 3)
                    fprintf(stderr, "  %s: (%.17g, %.17g) is nearest to %zu but not in its "
                            "cell\n", f[k].name, px, py, best);
            }
            CHECK_MSG(wrong == 0, "%s: %zu of %zu samples outside their nearest generator's "
                      "cell", f[k].name, wrong, checked);
            CHECK_MSG(checked > 10000, "%s: only %zu samples checked", f[k].name, checked);
        }
        /* numbered along rows of the domain, alternately left and right */
        size_t *perm = malloc(n * sizeof *perm);
        double *sorted = malloc(2 * n * sizeof *sorted);
        size_t rows = (size_t)sqrt((double)n) / 2 + 1;
        double h = (dom.ymax - dom.ymin) / (double)rows;
        for (size_t i = 0; i < n; i++) perm[i] = i;
        for (size_t i = 1; i < n; i++) {
            size_t p = perm[i], j = i;
            size_t rp = (size_t)((xy[2 * p + 1] - dom.ymin) / h);
            while (j > 0) {
                size_t o = perm[j - 1], ro = (size_t)((xy[2 * o + 1] - dom.ymin) / h);
                int after = ro < rp || (ro == rp && (rp % 2 ? xy[2 * o] >= xy[2 * p]
                                                            : xy[2 * o] <= xy[2 * p]));
                if (after) break;
                perm[j] = o, j--;
            }
            perm[j] = p;
        }
        for (size_t i = 0; i < n; i++)
            sorted[2 * i] = xy[2 * perm[i]], sorted[2 * i + 1] = xy[2 * perm[i] + 1];
        cvt_dt ds;
        cvt_cells cs;
        cvt_dt_init(&ds, CVT_NORM_LINF, NULL);
        cvt_cells_init(&cs, NULL);
        CHECK_OK(cvt_dt_build(&ds, sorted, n));
        cvt_status s3 = cvt_cells_build(&ds, &dom, &cs);
        CHECK_MSG(s3 == CVT_OK, "%s, numbered along rows: %s", f[k].name, cvt_status_str(s3));
        if (s == CVT_OK && s3 == CVT_OK) {
            size_t bad = 0;
            for (size_t i = 0; i < n; i++) {
                size_t p = perm[i];
                /* duplicates: which copy keeps the cell depends on the order */
                if (ds.dup_of[i] != i || dl.dup_of[p] != p) continue;
                size_t a0 = cl.start[p], an = cl.start[p + 1] - a0;
                size_t b0 = cs.start[i], bn = cs.start[i + 1] - b0;
                double aa = cvt_clip_area(cl.vx + a0, cl.vy + a0, an);
                double ab = cvt_clip_area(cs.vx + b0, cs.vy + b0, bn);
                if (!(fabs(aa - ab) <= 1e-12 * dom.area) && bad++ < 3)
                    fprintf(stderr, "  %s: generator %zu has area %.17g, %.17g numbered "
                            "along rows\n", f[k].name, p, aa, ab);
            }
            CHECK_MSG(bad == 0, "%s: %zu cells differ when numbered along rows", f[k].name,
                      bad);
        }
        cvt_cells_free(&cs);
        cvt_dt_free(&ds);
        free(sorted);
        free(perm);
        cvt_cells_free(&cl);
        cvt_cells_free(&c2);
        cvt_dt_free(&dl);
        cvt_dt_free(&d2);
        cvt_domain_free(&dom);
        free(f[k].xy);
    }
}

/* Points on ten vertical lines with wide gaps between: each cell is a
 * long strip, and the points of the next lines within its reach tie with
 * its generator in L-inf (the L2 rule settles them), so the certificate
 * searches large boxes (scanned point by point, not flooded).  The cells
 * of the L-inf and of the L2 triangulation have the same areas (1e-12 of
 * the domain's), which add up to the domain's (compensated sum), and a
 * sample lies in the cell of its nearest generator by the distance the
 * diagram uses, L-inf then L2 (samples tied in both to 1e-12 left out). */
static void test_cells_lines(void)
{
    const size_t n = 3000;
    double *xy = malloc(2 * n * sizeof *xy);
    cvt_rng r;
    cvt_rng_seed(&r, 78);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = 0.05 + 0.1 * (double)(cvt_rng_next(&r) % 10);
        xy[2 * i + 1] = cvt_rng_uniform(&r);
    }
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_dt dl, d2;
    cvt_cells cl, c2;
    cvt_dt_init(&dl, CVT_NORM_LINF, NULL);
    cvt_dt_init(&d2, CVT_NORM_L2, NULL);
    cvt_cells_init(&cl, NULL);
    cvt_cells_init(&c2, NULL);
    CHECK_OK(cvt_dt_build(&dl, xy, n));
    CHECK_OK(cvt_dt_build(&d2, xy, n));
    CHECK_OK(cvt_cells_build(&dl, &dom, &cl));
    CHECK_OK(linf_cells_of(&d2, &dom, &c2));
    double sum = 0, comp = 0;
    size_t differ = 0;
    for (size_t i = 0; i < n; i++) {
        size_t a0 = cl.start[i], an = cl.start[i + 1] - a0;
        size_t b0 = c2.start[i], bn = c2.start[i + 1] - b0;
        double aa = an ? cvt_clip_area(cl.vx + a0, cl.vy + a0, an) : 0.0;
        double ab = bn ? cvt_clip_area(c2.vx + b0, c2.vy + b0, bn) : 0.0;
        differ += !(fabs(aa - ab) <= 1e-12);
        double y = aa - comp, t = sum + y;
        comp = (t - sum) - y, sum = t;
    }
    CHECK_MSG(differ == 0, "%zu cells differ between the two triangulations", differ);
    CHECK_MSG(fabs(sum - 1.0) <= 1e-12, "the cells' areas add up to %.17g", sum);
    size_t wrong = 0, checked = 0;
    for (size_t q = 0; q < 20000; q++) {
        double px = cvt_rng_uniform(&r), py = cvt_rng_uniform(&r);
        size_t best = 0;
        double b1 = INFINITY, b2 = INFINITY, s1 = INFINITY, s2 = INFINITY;
        for (size_t i = 0; i < n; i++) {
            if (dl.dup_of[i] != i) continue;
            double dx = px - xy[2 * i], dy = py - xy[2 * i + 1];
            double d1 = linf(dx, dy), dd = dx * dx + dy * dy;
            if (d1 < b1 || (d1 == b1 && dd < b2)) s1 = b1, s2 = b2, b1 = d1, b2 = dd, best = i;
            else if (d1 < s1 || (d1 == s1 && dd < s2)) s1 = d1, s2 = dd;
        }
        if (s1 - b1 <= 1e-12 && s2 - b2 <= 1e-12) continue;
        checked++;
        size_t a0 = cl.start[best], an = cl.start[best + 1] - a0;
        if (!in_cell(cl.vx + a0, cl.vy + a0, an, px, py) && wrong++ < 3)
            fprintf(stderr, "  (%.17g, %.17g) is nearest to %zu but not in its cell\n", px, py,
                    best);
    }
    CHECK_MSG(wrong == 0 && checked > 19000, "%zu of %zu samples outside their nearest "
              "generator's cell", wrong, checked);
    cvt_cells_free(&cl);
    cvt_cells_free(&c2);
    cvt_dt_free(&dl);
    cvt_dt_free(&d2);
    cvt_domain_free(&dom);
    free(xy);
}

/* Generators closer than the cells' tolerance: points of a 30 x 30 lattice
 * drawn with repeats and moved by up to 1e-15, so most have a near twin.
 * A cell thinner than the tolerance is left empty (it used to stop the
 * build with an internal error); the cells still cover the domain (areas
 * to 1e-12), an empty cell's generator has another within 1e-12, and a
 * sample lies in the cell of its nearest generator unless two tie to
 * 1e-9 (the twins' order is below the doubles' resolution there). */
static void test_cells_near_duplicates(void)
{
    const size_t n = 2000;
    double *xy = malloc(2 * n * sizeof *xy);
    cvt_rng r;
    cvt_rng_seed(&r, 80);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = (double)(cvt_rng_next(&r) % 30) / 30 + 1e-15 * (cvt_rng_uniform(&r) - 0.5);
        xy[2 * i + 1] = (double)(cvt_rng_next(&r) % 30) / 30 + 1e-15 * (cvt_rng_uniform(&r) - 0.5);
    }
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, -0.1, -0.1, 1.1, 1.1));
    cvt_dt dt;
    cvt_cells c;
    cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
    cvt_cells_init(&c, NULL);
    CHECK_OK(cvt_dt_build(&dt, xy, n));
    cvt_status s = cvt_cells_build(&dt, &dom, &c);
    CHECK_MSG(s == CVT_OK, "cells: %s (%s)", cvt_status_str(s),
              s == CVT_ERR_INTERNAL ? cvt_last_internal_error() : "");
    if (s == CVT_OK) {
        double sum = 0, comp = 0;
        size_t empty = 0, lonely = 0;
        for (size_t i = 0; i < n; i++) {
            size_t a0 = c.start[i], an = c.start[i + 1] - a0;
            if (!an) {
                empty++;
                int twin = 0;
                for (size_t j = 0; j < n && !twin; j++)
                    twin = j != i && linf(xy[2 * j] - xy[2 * i], xy[2 * j + 1] - xy[2 * i + 1]) <= 1e-12;
                lonely += !twin;
                continue;
            }
            double y = cvt_clip_area(c.vx + a0, c.vy + a0, an) - comp, t = sum + y;
            comp = (t - sum) - y, sum = t;
        }
        CHECK_MSG(fabs(sum - dom.area) <= 1e-12 * dom.area, "the cells' areas add up to %.17g of %.17g",
                  sum, dom.area);
        CHECK_MSG(empty > 0 && lonely == 0, "%zu empty cells, %zu without a twin", empty, lonely);
        size_t wrong = 0, checked = 0;
        for (size_t q = 0; q < 20000; q++) {
            double px = -0.1 + 1.2 * cvt_rng_uniform(&r), py = -0.1 + 1.2 * cvt_rng_uniform(&r);
            size_t best = 0;
            double bd = INFINITY, second = INFINITY;
            for (size_t i = 0; i < n; i++) {
                if (dt.dup_of[i] != i) continue;
                double d = linf(px - xy[2 * i], py - xy[2 * i + 1]);
                if (d < bd) second = bd, bd = d, best = i;
                else if (d < second) second = d;
            }
            if (second - bd <= 1e-9) continue;
            checked++;
            size_t a0 = c.start[best], an = c.start[best + 1] - a0;
            if (!in_cell(c.vx + a0, c.vy + a0, an, px, py) && wrong++ < 3)
                fprintf(stderr, "  (%.17g, %.17g) is nearest to %zu but not in its cell\n", px, py,
                        best);
        }
        CHECK_MSG(wrong == 0 && checked > 2000, "%zu of %zu samples outside their nearest "
                  "generator's cell", wrong, checked);
        fprintf(stderr, "  %zu empty cells of %zu; %zu samples checked\n", empty, n, checked);
    }
    cvt_cells_free(&c);
    cvt_dt_free(&dt);
    cvt_domain_free(&dom);
    free(xy);
}

/* Flips the edge of t opposite its vertex k when the quadrilateral is
 * strictly convex and both triangles are finite; 1 when flipped.  Keeps
 * the adjacency symmetric and vert_tri right, so the result is a valid
 * triangulation of the points, though no Delaunay one. */
static int flip_edge(cvt_dt *dt, const double *xy, cvt_idx t, int k)
{
    const size_t nt = dt->n_tri;
    cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    cvt_idx u = ta[3 * (size_t)t + (size_t)k];
    if ((size_t)u >= nt) return 0;
    cvt_idx c = tv[3 * (size_t)t + (size_t)k], a = tv[3 * (size_t)t + (size_t)(k + 1) % 3];
    cvt_idx b = tv[3 * (size_t)t + (size_t)(k + 2) % 3];
    int j = ta[3 * (size_t)u] == t ? 0 : ta[3 * (size_t)u + 1] == t ? 1 : 2;
    cvt_idx d = tv[3 * (size_t)u + (size_t)j];
    const double *pa = xy + 2 * (size_t)a, *pb = xy + 2 * (size_t)b;
    const double *pc = xy + 2 * (size_t)c, *pd = xy + 2 * (size_t)d;
    if (cvt_orient2d(pc, pa, pd, NULL) <= 0 || cvt_orient2d(pd, pb, pc, NULL) <= 0) return 0;
    cvt_idx n_bc = ta[3 * (size_t)t + (size_t)(k + 1) % 3], n_ca = ta[3 * (size_t)t + (size_t)(k + 2) % 3];
    cvt_idx n_ad = ta[3 * (size_t)u + (size_t)(j + 1) % 3], n_db = ta[3 * (size_t)u + (size_t)(j + 2) % 3];
    /* t = (c, a, d), u = (d, b, c) */
    tv[3 * (size_t)t] = c, tv[3 * (size_t)t + 1] = a, tv[3 * (size_t)t + 2] = d;
    ta[3 * (size_t)t] = n_ad, ta[3 * (size_t)t + 1] = u, ta[3 * (size_t)t + 2] = n_ca;
    tv[3 * (size_t)u] = d, tv[3 * (size_t)u + 1] = b, tv[3 * (size_t)u + 2] = c;
    ta[3 * (size_t)u] = n_bc, ta[3 * (size_t)u + 1] = t, ta[3 * (size_t)u + 2] = n_db;
    for (int q = 0; q < 3; q++) {
        if (ta[3 * (size_t)n_ad + (size_t)q] == u) ta[3 * (size_t)n_ad + (size_t)q] = t;
        if (ta[3 * (size_t)n_bc + (size_t)q] == t) ta[3 * (size_t)n_bc + (size_t)q] = u;
    }
    if (dt->vert_tri[a] == u) dt->vert_tri[a] = t;
    if (dt->vert_tri[b] == t) dt->vert_tri[b] = u;
    return 1;
}

/* Points on ten vertical lines (20000, seed 80) on their L-inf
 * triangulation and on it with random edges flipped (a try for every
 * edge and a third)
 * (no Delaunay triangulation in either norm): the same cells, by area to
 * 1e-12.  Each cell is a strip reaching halfway to the next lines, whose
 * box holds hundreds of points of them: the scan of large boxes over the
 * grid's boxes (scan_boxes), which the certificate's giving up on such
 * ties sets up, is what finds the neighbours a flipped ring lost.  (On
 * the triangulation itself the ring has them all, so a scan that dropped
 * too much would not show there.) */
static void test_cells_lines_flipped(void)
{
    const size_t n = 20000;
    double *xy = malloc(2 * n * sizeof *xy);
    cvt_rng r;
    cvt_rng_seed(&r, 80);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = 0.05 + 0.1 * (double)(cvt_rng_next(&r) % 10);
        xy[2 * i + 1] = cvt_rng_uniform(&r);
    }
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_dt dl, df;
    cvt_cells cl, cf;
    cvt_dt_init(&dl, CVT_NORM_LINF, NULL);
    cvt_dt_init(&df, CVT_NORM_LINF, NULL);
    cvt_cells_init(&cl, NULL);
    cvt_cells_init(&cf, NULL);
    CHECK_OK(cvt_dt_build(&dl, xy, n));
    CHECK_OK(cvt_dt_build(&df, xy, n));
    size_t flips = 0;
    for (size_t k = 0; k < 2 * df.n_tri; k++)
        flips += (size_t)flip_edge(&df, xy, (cvt_idx)(cvt_rng_next(&r) % df.n_tri),
                                   (int)(cvt_rng_next(&r) % 3));
    char why[256] = "";
    CHECK_MSG(cvt_dt_check(&df, why, sizeof why) == CVT_OK, "flipped: %s", why);
    CHECK_OK(cvt_cells_build(&dl, &dom, &cl));
    CHECK_OK(cvt_cells_build(&df, &dom, &cf));
    size_t differ = 0;
    double sum = 0, comp = 0;
    for (size_t i = 0; i < n; i++) {
        size_t a0 = cl.start[i], an = cl.start[i + 1] - a0;
        size_t b0 = cf.start[i], bn = cf.start[i + 1] - b0;
        double aa = an ? cvt_clip_area(cl.vx + a0, cl.vy + a0, an) : 0.0;
        double ab = bn ? cvt_clip_area(cf.vx + b0, cf.vy + b0, bn) : 0.0;
        if (!(fabs(aa - ab) <= 1e-12) && differ++ < 3)
            fprintf(stderr, "  cell %zu: area %.17g on the triangulation, %.17g flipped\n", i, aa,
                    ab);
        double y = ab - comp, t = sum + y;
        comp = (t - sum) - y, sum = t;
    }
    fprintf(stderr, "  %zu edges flipped, %zu cells differ\n", flips, differ);
    CHECK_MSG(flips > n / 4, "only %zu edges flipped", flips);
    CHECK_MSG(differ == 0, "%zu cells differ on the flipped triangulation", differ);
    CHECK_MSG(fabs(sum - 1.0) <= 1e-12, "the flipped cells' areas add up to %.17g", sum);
    cvt_cells_free(&cl);
    cvt_cells_free(&cf);
    cvt_dt_free(&dl);
    cvt_dt_free(&df);
    cvt_domain_free(&dom);
    free(xy);
}

/* cvt_dt_check_squares against the brute force on triangulations that are
 * not empty-square: a build of random points, then of integer points with
 * repeats (ties on the squares' sides), each with random edges flipped.
 * Every triangle the brute force finds holding a point strictly inside is
 * found (the brute force shrinks the squares by 1e-12, the check is exact,
 * so it may find a few more, never fewer), and after a fresh build none. */
static void test_check_squares(void)
{
    for (int set = 0; set < 2; set++) {
        const size_t n = 2000;
        double *xy = malloc(2 * n * sizeof *xy);
        cvt_rng r;
        cvt_rng_seed(&r, 61 + (uint64_t)set);
        for (size_t i = 0; i < 2 * n; i++)
            xy[i] = set ? (double)(cvt_rng_next(&r) % 60) : cvt_rng_uniform(&r);
        cvt_dt dt;
        cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        size_t held = 1;
        char why[160];
        CHECK_OK(cvt_dt_check_squares(&dt, &held, NULL, why, sizeof why));
        CHECK_MSG(held == 0, "set %d as built: %zu triangles hold a point (%s)", set, held, why);
        size_t flips = 0;
        for (int k = 0; k < 400; k++)
            flips += (size_t)flip_edge(&dt, xy, (cvt_idx)(cvt_rng_next(&r) % dt.n_tri),
                                       (int)(cvt_rng_next(&r) % 3));
        size_t brute = holding_triangles(&dt, set ? "integer points, flipped" : "random, flipped", xy, n);
        CHECK_OK(cvt_dt_check_squares(&dt, &held, NULL, why, sizeof why));
        CHECK_MSG(brute > 0 && held >= brute && held <= brute + brute / 10 + 2,
                  "set %d after %zu flips: the check finds %zu, the brute force %zu", set, flips,
                  held, brute);
        fprintf(stderr, "  %s, %zu flips: %zu triangles hold a point (brute force %zu)\n",
                set ? "integer points" : "random points", flips, held, brute);
        cvt_dt dl2;
        cvt_dt_init(&dl2, CVT_NORM_L2, NULL);
        CHECK_OK(cvt_dt_build(&dl2, xy, n));
        CHECK(cvt_dt_check_squares(&dl2, &held, NULL, why, sizeof why) == CVT_ERR_INPUT);
        cvt_dt_free(&dl2);
        cvt_dt_free(&dt);
        free(xy);
    }
}

/* The local certificate of the cells (cvt_cells_linf.c, certify): every
 * triangle it marks good without a scan has an exact closed circumsquare
 * that holds no generator but its three vertices.  Brute force over every
 * point, with the exact in-square test (cvt_insquare_strict: 0 on the
 * boundary counts as held) and an independent rounded test against the
 * centre and half side of cvt_linf_circumsquare.  On L-inf and L2
 * triangulations of every fixture, of integer points with ties
 * everywhere, and of random points whose L2 triangulation was then
 * scrambled by random flips (a valid triangulation, far from any
 * Delaunay one), whose L-inf cells must also have the areas of those of
 * the L-inf triangulation.  Not vacuous: on the L-inf triangulations of
 * random points it certifies at least 90% of the triangles (half of them
 * for 200 points, where the hull's share is larger; three quarters with a
 * lattice patch of a seventh of the points). */
static void test_certificate(void)
{
    fixture f[MAX_FIXTURES];
    size_t nf = make_fixtures(f);
    {
        size_t n = 600;
        f[nf].n = n, f[nf].xy = malloc(2 * n * sizeof(double));
        cvt_rng r;
        cvt_rng_seed(&r, 91);
        for (size_t i = 0; i < 2 * n; i++) f[nf].xy[i] = (double)(cvt_rng_next(&r) % 40) * 0.025;
        snprintf(f[nf].name, sizeof f[nf].name, "integer points 40x40, scaled");
        nf++;
    }
    {
        /* ties in one corner only: the certificate fails there and
         * certifies the rest */
        size_t n = 3000;
        f[nf].n = n, f[nf].xy = malloc(2 * n * sizeof(double));
        cvt_rng r;
        cvt_rng_seed(&r, 79);
        lattice_patch_points(f[nf].xy, n, &r);
        snprintf(f[nf].name, sizeof f[nf].name, "random %zu with a lattice patch", n);
        nf++;
    }
    {
        /* integer points, no two sharing a coordinate: unique squares,
         * fourth points on them everywhere */
        size_t n = 400;
        f[nf].n = n, f[nf].xy = malloc(2 * n * sizeof(double));
        cvt_rng r;
        cvt_rng_seed(&r, 94);
        permutation_points(f[nf].xy, n, &r);
        snprintf(f[nf].name, sizeof f[nf].name, "permutation points %zu", n);
        nf++;
    }
    size_t flipped_set = nf;
    {
        size_t n = 1500;
        f[nf].n = n, f[nf].xy = malloc(2 * n * sizeof(double));
        cvt_rng r;
        cvt_rng_seed(&r, 92);
        for (size_t i = 0; i < 2 * n; i++) f[nf].xy[i] = cvt_rng_uniform(&r);
        snprintf(f[nf].name, sizeof f[nf].name, "random %zu, flipped", n);
        nf++;
    }
    for (size_t k = 0; k < nf; k++) {
        const size_t n = f[k].n;
        const double *xy = f[k].xy;
        cvt_domain dom;
        padded_box(xy, n, &dom);
        for (int norm = 0; norm < 2; norm++) {
            if (k == flipped_set && norm == 1) continue;
            cvt_dt dt;
            cvt_cells c;
            cvt_dt_init(&dt, norm ? CVT_NORM_LINF : CVT_NORM_L2, NULL);
            cvt_cells_init(&c, NULL);
            CHECK_OK(cvt_dt_build(&dt, xy, n));
            size_t flips = 0;
            if (k == flipped_set) {
                cvt_rng r;
                cvt_rng_seed(&r, 93);
                for (size_t q = 0; q < 4 * n; q++)
                    flips += (size_t)flip_edge(&dt, xy, (cvt_idx)(cvt_rng_next(&r) % dt.n_tri),
                                               (int)(cvt_rng_next(&r) % 3));
            }
            unsigned char *good = malloc(dt.n_tri + 1);
            CHECK_OK(cvt_cells_linf_certified(&dt, &dom, &c, good));
            size_t certified = 0, bad = 0, bad_rounded = 0;
            for (size_t t = 0; t < dt.n_tri; t++) {
                if (!good[t]) continue;
                certified++;
                const cvt_idx *v = dt.tri_v + 3 * t;
                const double *pa = xy + 2 * (size_t)v[0], *pb = xy + 2 * (size_t)v[1];
                const double *pc = xy + 2 * (size_t)v[2];
                double cx, cy, half;
                int kind = cvt_linf_circumsquare(pa, pb, pc, &cx, &cy, &half);
                CHECK_MSG(kind == 1, "%s: certified triangle %zu has no unique circumsquare",
                          f[k].name, t);
                for (size_t p = 0; p < n; p++) {
                    if (dt.dup_of[p] != p || p == v[0] || p == v[1] || p == v[2]) continue;
                    const double *pp = xy + 2 * p;
                    if (cvt_insquare_strict(pa, pb, pc, pp) >= 0 && bad++ < 3)
                        fprintf(stderr, "  %s (%s triangulation): certified triangle %zu "
                                "holds point %zu\n", f[k].name, norm ? "L-inf" : "L2", t, p);
                    if (kind == 1 && linf(pp[0] - cx, pp[1] - cy) < half * (1 - 1e-12))
                        bad_rounded++;
                }
            }
            CHECK_MSG(bad == 0 && bad_rounded == 0,
                      "%s (%s triangulation%s): %zu certified squares hold a point (%zu by "
                      "the rounded test)", f[k].name, norm ? "L-inf" : "L2",
                      flips ? ", flipped" : "", bad, bad_rounded);
            if (norm && strncmp(f[k].name, "random", 6) == 0 && n >= 200) {
                /* the hull's triples (often without a circumsquare) fail
                 * their edges, and cost the small sets more */
                double want = strstr(f[k].name, "patch") ? 0.75 : n >= 1000 ? 0.9 : 0.5;
                fprintf(stderr, "  %s: %zu of %zu triangles certified\n", f[k].name, certified,
                        dt.n_tri);
                CHECK_MSG(certified >= want * (double)dt.n_tri,
                          "%s: only %zu of %zu triangles certified", f[k].name, certified,
                          dt.n_tri);
            }
            if (k == flipped_set) {
                /* the scrambled triangulation's cells against the L-inf one's */
                CHECK_MSG(flips > n / 2, "%s: only %zu flips", f[k].name, flips);
                cvt_dt dl;
                cvt_cells cl;
                cvt_dt_init(&dl, CVT_NORM_LINF, NULL);
                cvt_cells_init(&cl, NULL);
                CHECK_OK(cvt_dt_build(&dl, xy, n));
                CHECK_OK(cvt_cells_build(&dl, &dom, &cl));
                CHECK_OK(linf_cells_of(&dt, &dom, &c));
                size_t differ = 0;
                for (size_t i = 0; i < n; i++) {
                    size_t a0 = cl.start[i], an = cl.start[i + 1] - a0;
                    size_t b0 = c.start[i], bn = c.start[i + 1] - b0;
                    double aa = an ? cvt_clip_area(cl.vx + a0, cl.vy + a0, an) : 0.0;
                    double ab = bn ? cvt_clip_area(c.vx + b0, c.vy + b0, bn) : 0.0;
                    differ += !(fabs(aa - ab) <= 1e-12 * dom.area);
                }
                CHECK_MSG(differ == 0, "%s: %zu cells differ from the L-inf triangulation's",
                          f[k].name, differ);
                cvt_cells_free(&cl);
                cvt_dt_free(&dl);
            }
            free(good);
            cvt_cells_free(&c);
            cvt_dt_free(&dt);
        }
        cvt_domain_free(&dom);
        free(f[k].xy);
    }
}

/* The certificate next to one bad edge: an L-inf triangulation with one
 * random edge flipped (when its quadrilateral is convex), which usually
 * leaves the two new triangles' squares holding a point and every other
 * edge passing.  Each time, no triangle the certificate marks good holds a
 * point (brute force, exact), while the triangles holding one are there
 * to be missed (counted).  Random points, and integer points with no
 * shared coordinate (fourth points on the squares everywhere). */
static void test_certificate_one_flip(void)
{
    for (int set = 0; set < 2; set++) {
        const size_t n = 300;
        double *xy = malloc(2 * n * sizeof *xy);
        cvt_rng r;
        cvt_rng_seed(&r, 95 + (uint64_t)set);
        if (set == 0) {
            for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&r);
        } else {
            permutation_points(xy, n, &r);
        }
        const char *name = set ? "permutation points 300" : "random 300";
        double hi = set ? (double)n : 1.0;
        cvt_domain dom;
        cvt_domain_init(&dom, NULL);
        CHECK_OK(cvt_domain_box(&dom, -0.1 * hi, -0.1 * hi, 1.1 * hi, 1.1 * hi));
        cvt_dt dt;
        cvt_cells c;
        cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
        cvt_cells_init(&c, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        unsigned char *good = malloc(dt.n_tri + 1);
        size_t trials = 0, holding = 0, bad = 0, certified = 0;
        for (size_t q = 0; q < 600 && trials < 120; q++) {
            cvt_idx t = (cvt_idx)(cvt_rng_next(&r) % dt.n_tri);
            if (!flip_edge(&dt, xy, t, (int)(cvt_rng_next(&r) % 3))) continue;
            trials++;
            CHECK_OK(cvt_cells_linf_certified(&dt, &dom, &c, good));
            for (size_t u = 0; u < dt.n_tri; u++) {
                const cvt_idx *v = dt.tri_v + 3 * u;
                const double *pa = xy + 2 * (size_t)v[0], *pb = xy + 2 * (size_t)v[1];
                const double *pc = xy + 2 * (size_t)v[2];
                double cx, cy, half;
                if (cvt_linf_circumsquare(pa, pb, pc, &cx, &cy, &half) != 1) continue;
                int holds = 0;
                for (size_t p = 0; p < n && !holds; p++)
                    holds = p != v[0] && p != v[1] && p != v[2] &&
                            cvt_insquare_strict(pa, pb, pc, xy + 2 * p) >= 0;
                holding += (size_t)holds;
                certified += good[u];
                if (holds && good[u] && bad++ < 3)
                    fprintf(stderr, "  %s, flip %zu: certified triangle %zu holds a point\n",
                            name, trials, u);
            }
            /* the edge back (the new diagonal is t's edge opposite its
             * vertex 1) */
            CHECK(flip_edge(&dt, xy, t, 1));
        }
        fprintf(stderr, "  %s: %zu flips, %zu triangles holding a point, %zu certified\n",
                name, trials, holding, certified);
        CHECK_MSG(trials >= 100 && holding >= trials && certified >= 50 * trials,
                  "%s: the trials do not test much (%zu flips, %zu holding, %zu certified)",
                  name, trials, holding, certified);
        CHECK_MSG(bad == 0, "%s: %zu certified triangles hold a point", name, bad);
        free(good);
        cvt_cells_free(&c);
        cvt_dt_free(&dt);
        cvt_domain_free(&dom);
        free(xy);
    }
}

/* ---- threads: the same cells, bit for bit, on any number of them ---- */

/* n points for set k of test_cells_threads, named in name. */
static size_t thread_set(int k, double *xy, char *name, size_t len)
{
    cvt_rng r;
    cvt_rng_seed(&r, 700 + (uint64_t)k);
    size_t n = 0;
    switch (k) {
    case 0: /* numbered at random: renumbered, then gathered */
        n = 40000;
        for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&r);
        snprintf(name, len, "random %zu", n);
        break;
    case 1: /* jittered grid, numbered along its rows (walked in place) */
        n = 200 * 200;
        for (size_t i = 0; i < n; i++) {
            size_t x = i % 200, y = i / 200;
            if (y % 2) x = 199 - x;
            xy[2 * i] = ((double)x + 0.5 + 0.3 * (cvt_rng_uniform(&r) - 0.5)) / 200;
            xy[2 * i + 1] = ((double)y + 0.5 + 0.3 * (cvt_rng_uniform(&r) - 0.5)) / 200;
        }
        snprintf(name, len, "jittered grid 200x200");
        break;
    case 2: /* a lattice: the certificate gives up, every square is scanned */
        n = 150 * 150;
        for (size_t i = 0; i < n; i++)
            xy[2 * i] = (0.5 + (double)(i % 150)) / 150, xy[2 * i + 1] = (0.5 + (double)(i / 150)) / 150;
        snprintf(name, len, "lattice 150x150");
        break;
    case 3: /* ties in a part only: some blocks give up */
        n = 30000;
        lattice_patch_points(xy, n, &r);
        snprintf(name, len, "random %zu with a lattice patch", n);
        break;
    case 4: /* two tight clusters: the certificate floods, each thread with
             * marks of its own */
        n = 20000;
        for (size_t i = 0; i < n; i++) {
            double o = i < n / 2 ? 0.1 : 0.8;
            xy[2 * i] = o + 1e-3 * cvt_rng_uniform(&r), xy[2 * i + 1] = o + 1e-3 * cvt_rng_uniform(&r);
        }
        snprintf(name, len, "two clusters of %zu", n / 2);
        break;
    default: /* ten vertical lines: long strips, danger boxes point by point */
        n = 20000;
        for (size_t i = 0; i < n; i++)
            xy[2 * i] = 0.05 + 0.1 * (double)(i % 10), xy[2 * i + 1] = cvt_rng_uniform(&r);
        snprintf(name, len, "ten lines of %zu", n / 10);
        break;
    }
    return n;
}

static int same_cells(const cvt_cells *a, const cvt_cells *b, size_t n)
{
    return a->start[n] == b->start[n] && !memcmp(a->start, b->start, (n + 1) * sizeof *a->start) &&
           !memcmp(a->vx, b->vx, a->start[n] * sizeof *a->vx) &&
           !memcmp(a->vy, b->vy, a->start[n] * sizeof *a->vy) && a->n_clipped == b->n_clipped;
}

/* Every set built in the calling thread, and then on 2, 3 and 5 threads
 * (the last one twice, its buffers reused), must give the same rows and
 * the same vertices, bit for bit; the serial cells' areas add up to the
 * domain's.  The sets take every way of the threaded build: a random
 * numbering (renumbered, gathered from the threads' pieces), numbered
 * along a curve (joined in place), a lattice (the certificate gives up),
 * a lattice patch, two clusters (floods), ten lines. */
static void test_cells_threads(void)
{
    double *xy = malloc(2 * 40000 * sizeof *xy);
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    for (int k = 0; k < 6; k++) {
        char name[64];
        size_t n = thread_set(k, xy, name, sizeof name);
        cvt_dt dt;
        cvt_cells one, many;
        cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
        cvt_cells_init(&one, NULL);
        cvt_cells_init(&many, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        CHECK_OK(cvt_cells_build(&dt, &dom, &one));
        double sum = 0, comp = 0;
        for (size_t i = 0; i < n; i++) {
            size_t a0 = one.start[i], an = one.start[i + 1] - a0;
            double y = cvt_clip_area(one.vx + a0, one.vy + a0, an) - comp, t = sum + y;
            comp = (t - sum) - y, sum = t;
        }
        CHECK_MSG(fabs(sum - 1) <= 1e-12, "%s: the cells' areas add up to %.17g", name, sum);
        const int counts[] = {2, 3, 5, 5};
        int differ = 0;
        for (int q = 0; q < 4; q++) {
            CHECK_OK(cvt_cells_set_threads(&many, counts[q]));
            cvt_status s = cvt_cells_build(&dt, &dom, &many);
            CHECK_MSG(s == CVT_OK, "%s, %d threads: %s (%s)", name, counts[q], cvt_status_str(s),
                      s == CVT_ERR_INTERNAL ? cvt_last_internal_error() : "");
            int same = s == CVT_OK && same_cells(&one, &many, n);
            CHECK_MSG(same, "%s: %d threads give other cells", name, counts[q]);
            differ += !same;
        }
        fprintf(stderr, "  %s: %u vertices, %s on 2, 3, 5 threads\n", name, one.start[n],
                differ ? "OTHER CELLS" : "the same cells");
        cvt_cells_free(&one);
        cvt_cells_free(&many);
        cvt_dt_free(&dt);
    }
    {
        /* a convex polygon (a hexagon), not a box: the cells' domain test
         * on every thread */
        double loop[12];
        for (int k = 0; k < 6; k++) {
            double a = k * 1.0471975511965976; /* k pi / 3 */
            loop[2 * k] = 0.5 + 0.5 * cos(a), loop[2 * k + 1] = 0.5 + 0.5 * sin(a);
        }
        const double *lp[1] = {loop};
        size_t cnt[1] = {6}, bl, bv;
        cvt_domain hex;
        cvt_domain_init(&hex, NULL);
        CHECK_OK(cvt_domain_polygon(&hex, 1, lp, cnt, &bl, &bv));
        cvt_rng r;
        cvt_rng_seed(&r, 77);
        size_t n = 20000, k = 0;
        while (k < n) {
            double p[2] = {cvt_rng_uniform(&r), cvt_rng_uniform(&r)};
            if (cvt_domain_contains(&hex, p)) xy[2 * k] = p[0], xy[2 * k + 1] = p[1], k++;
        }
        cvt_dt dt;
        cvt_cells one, many;
        cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
        cvt_cells_init(&one, NULL);
        cvt_cells_init(&many, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        CHECK_OK(cvt_cells_build(&dt, &hex, &one));
        CHECK_OK(cvt_cells_set_threads(&many, 3));
        CHECK_OK(cvt_cells_build(&dt, &hex, &many));
        CHECK_MSG(same_cells(&one, &many, n), "a hexagon: 3 threads give other cells");
        fprintf(stderr, "  %zu points in a hexagon: %s on 3 threads\n", n,
                same_cells(&one, &many, n) ? "the same cells" : "OTHER CELLS");
        cvt_cells_free(&one);
        cvt_cells_free(&many);
        cvt_dt_free(&dt);
        cvt_domain_free(&hex);
    }
    cvt_cells many;
    cvt_cells_init(&many, NULL);
    CHECK(cvt_cells_set_threads(&many, -1) == CVT_ERR_INPUT);
    CHECK(cvt_cells_set_threads(&many, CVT_POOL_MAX + 1) == CVT_ERR_INPUT);
    CHECK_OK(cvt_cells_set_threads(&many, 0));
    CHECK(many.threads == cvt_pool_cpus() || (many.threads <= 1 && cvt_pool_cpus() == 1));
    cvt_cells_free(&many);
    cvt_domain_free(&dom);
    free(xy);
}

/* Out of memory on threads: the k-th allocation of setting the threads up
 * and of two builds fails, for every k until none does; each call then
 * answers CVT_ERR_NOMEM or succeeds with the serial cells, and nothing is
 * left allocated after cvt_cells_free. */
static void test_cells_threads_nomem(void)
{
    const size_t n = 20000;
    double *xy = malloc(2 * n * sizeof *xy);
    char name[64];
    size_t got = thread_set(4, xy, name, sizeof name); /* two clusters: floods too */
    CHECK(got == n);
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_dt dt;
    cvt_cells one;
    cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
    cvt_cells_init(&one, NULL);
    CHECK_OK(cvt_dt_build(&dt, xy, n));
    CHECK_OK(cvt_cells_build(&dt, &dom, &one));
    int done = 0, bad = 0;
    long k;
    for (k = 0; k < 400 && !done; k++) {
        h_failing f;
        h_failing_init(&f, k);
        cvt_allocator a = {h_fail_alloc, h_fail_realloc, h_fail_free, &f};
        cvt_cells c;
        cvt_cells_init(&c, &a);
        cvt_status s = cvt_cells_set_threads(&c, 3);
        int ok = s == CVT_OK;
        for (int b = 0; b < 2 && s == CVT_OK; b++) {
            s = cvt_cells_build(&dt, &dom, &c);
            if (s == CVT_OK && !same_cells(&one, &c, n)) bad++;
            ok = ok && s == CVT_OK;
        }
        if (s != CVT_OK && s != CVT_ERR_NOMEM) bad++;
        done = ok;
        cvt_cells_free(&c);
        CHECK_MSG(atomic_load(&f.live) == 0, "allocation %ld failing: %ld blocks left", k,
                  (long)atomic_load(&f.live));
    }
    CHECK_MSG(done, "still failing after %ld allocations", k);
    CHECK_MSG(bad == 0, "%d builds gave another status or other cells", bad);
    fprintf(stderr, "  every one of the first %ld allocations failed in turn\n", k - 1);
    cvt_cells_free(&one);
    cvt_dt_free(&dt);
    cvt_domain_free(&dom);
    free(xy);
}

/* On threads the first build sizes everything: a second build of the
 * same triangulation allocates nothing, in both norms, for randomly
 * numbered generators (renumbered, then gathered into the output) and for
 * generators numbered along a curve (joined in place).  The gathered
 * output once grew by half again, past the threads' own arrays, which
 * then grew to match in the second build (and allocated in a Lloyd
 * run's second iteration).  The threads past the first hold a share of
 * the output, not all of it (cvt_cells_share_room): on 6 threads their
 * vertex arrays together hold at most 2.5 times the output's room, where
 * each once held all of it.  The cells are those of one thread. */
static void test_cells_threads_settle(void)
{
    const size_t n = 30000;
    double *xy = malloc(2 * n * sizeof *xy);
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    for (int job = 0; job < 8; job++) {
        const int linf = job & 1, along = (job >> 1) & 1, threads = job & 4 ? 6 : 3;
        cvt_rng r;
        cvt_rng_seed(&r, 77);
        const size_t side = 173; /* side * side <= n: the rest uniform */
        for (size_t i = 0; i < n; i++) {
            if (along && i < side * side) {
                xy[2 * i] = ((double)(i % side) + 0.5 + 0.3 * (cvt_rng_uniform(&r) - 0.5)) / side;
                xy[2 * i + 1] = ((double)(i / side) + 0.5 + 0.3 * (cvt_rng_uniform(&r) - 0.5)) / side;
            } else {
                xy[2 * i] = cvt_rng_uniform(&r), xy[2 * i + 1] = cvt_rng_uniform(&r);
            }
        }
        const size_t m = along ? side * side : n;
        char name[96];
        snprintf(name, sizeof name, "%s, %s, %d threads", linf ? "L-inf" : "L2",
                 along ? "numbered along rows" : "numbered at random", threads);
        cvt_dt dt;
        cvt_dt_init(&dt, linf ? CVT_NORM_LINF : CVT_NORM_L2, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, m));
        cvt_cells one;
        cvt_cells_init(&one, NULL);
        CHECK_OK(cvt_cells_build(&dt, &dom, &one));
        h_failing f;
        h_failing_init(&f, -1);
        cvt_allocator a = {h_fail_alloc, h_fail_realloc, h_fail_free, &f};
        cvt_cells c;
        cvt_cells_init(&c, &a);
        CHECK_OK(cvt_cells_set_threads(&c, threads));
        CHECK_OK(cvt_cells_build(&dt, &dom, &c));
        long first = atomic_load(&f.calls);
        CHECK_OK(cvt_cells_build(&dt, &dom, &c));
        long second = atomic_load(&f.calls) - first;
        CHECK_OK(cvt_cells_build(&dt, &dom, &c));
        long third = atomic_load(&f.calls) - first - second;
        CHECK_MSG(second == 0 && third == 0, "%s: %ld allocations in the second build, %ld in "
                  "the third (%ld in the first)", name, second, third, first);
        CHECK_MSG(same_cells(&one, &c, m), "%s: not the cells of one thread", name);
        size_t held = 0;
        for (int w = 1; w < threads; w++) held += c.work[w].cap_v;
        CHECK_MSG(2 * held <= 5 * c.cap_v, "%s: the threads past the first hold %zu vertices, "
                  "the output %zu", name, held, c.cap_v);
        cvt_cells_free(&c);
        cvt_cells_free(&one);
        cvt_dt_free(&dt);
    }
    cvt_domain_free(&dom);
    free(xy);
}

int main(void)
{
    RUN(test_bisector);
    RUN(test_grid);
    RUN(test_dt_local_delaunay);
    RUN(test_dt_empty_square);
    RUN(test_dt_rebuild_empty_square);
    RUN(test_cells_any_triangulation);
    RUN(test_cells_lines);
    RUN(test_cells_lines_flipped);
    RUN(test_cells_near_duplicates);
    RUN(test_certificate);
    RUN(test_certificate_one_flip);
    RUN(test_check_squares);
    RUN(test_cells_threads);
    RUN(test_cells_threads_nomem);
    RUN(test_cells_threads_settle);
    return harness_summary("test_cells_linf");
}
