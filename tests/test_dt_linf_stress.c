/* Stress test of the L-infinity triangulation's global empty-square
 * property on point sets full of shared coordinates, where local in-square
 * flips stall or cycle (quadrilaterals with three points on one line):
 *   - points on a few vertical lines (x from a small set, y uniform);
 *   - the same on a few horizontal lines;
 *   - both at once (half the points on vertical lines, half on horizontal);
 *   - both at once on 3 to 5 lines each way at the same coordinates (the
 *     lines of a coarse grid, crossing at points of the set's lines);
 *   - integer points with repeats (duplicates merged by the build);
 * and each of them turned by a quarter (x, y) -> (-y, x): the conflict rules
 * commute with quarter turns, so the turned set must pass as well.
 *
 * Oracle, by brute force with the exact strict test (cvt_insquare_strict):
 * for every finite triangle with a circumsquare (unique or sliding), no
 * input point other than its vertices lies strictly inside its conflict
 * region (the square; for a sliding family the rectangle common to all
 * its squares), triangles touching the hull included (the L-inf Delaunay
 * graph can leave pockets along the hull that some triangle must fill
 * whatever the triangulation, see cvt_dt.h; no set here has one).  Every
 * triangulation must also pass cvt_dt_check (counter-clockwise, symmetric
 * adjacency, Euler, convex hull), and two builds of one set agree.
 *
 * Before the settling pass of the triangulation (cvt_dt.c, linf_settle),
 * 7 of the first 64 sets kept 300 such triangles in all, in sheared strips
 * and fans between lines; it must leave none.  The lines at shared
 * coordinates kept fans after it (a few sets in twenty, tens to hundreds
 * of triangles each: 3 of these 16 sets, 583 triangles) until insertion
 * tested the squares the cells' diagram meets (cvt_pred_linf.c, section
 * 6). */
#include "cvt_dt.h"
#include "cvt_pred.h"
#include "harness.h"

#include <stdlib.h>
#include <string.h>

int cvt_linf_circumsquare(const double *a, const double *b, const double *c,
                          double *cx, double *cy, double *half);

/* Points sorted by x, for the range queries of the oracle. */
typedef struct by_x {
    const double *xy;
    size_t *ord;
    size_t n;
} by_x;

static const double *g_xy;

/* by x, then by y (for the runs of one x: points on a vertical line) */
static int cmp_x(const void *pa, const void *pb)
{
    const double *a = g_xy + 2 * *(const size_t *)pa, *b = g_xy + 2 * *(const size_t *)pb;
    if (a[0] != b[0]) return (a[0] > b[0]) - (a[0] < b[0]);
    return (a[1] > b[1]) - (a[1] < b[1]);
}

/* First position from lo on whose x is > x. */
static size_t past_x(const by_x *o, size_t lo, double x)
{
    size_t hi = o->n;
    while (lo < hi) {
        size_t m = lo + (hi - lo) / 2;
        if (o->xy[2 * o->ord[m]] <= x) lo = m + 1;
        else hi = m;
    }
    return lo;
}

/* First position in o->ord[lo..hi) (one run of equal x) whose y is >= y. */
static size_t lower_y(const by_x *o, size_t lo, size_t hi, double y)
{
    while (lo < hi) {
        size_t m = lo + (hi - lo) / 2;
        if (o->xy[2 * o->ord[m] + 1] < y) lo = m + 1;
        else hi = m;
    }
    return lo;
}

/* First position in o->ord whose x is >= x. */
static size_t lower_x(const by_x *o, double x)
{
    size_t lo = 0, hi = o->n;
    while (lo < hi) {
        size_t m = lo + (hi - lo) / 2;
        if (o->xy[2 * o->ord[m]] < x) lo = m + 1;
        else hi = m;
    }
    return lo;
}

/* Triangles of dt holding an input point strictly inside their conflict
 * region; the first is printed.  Exact. */
static size_t holding(const cvt_dt *dt, const char *name, const double *xy, size_t n)
{
    by_x o = {xy, malloc(n * sizeof(size_t)), n};
    for (size_t i = 0; i < n; i++) o.ord[i] = i;
    g_xy = xy;
    qsort(o.ord, n, sizeof *o.ord, cmp_x);
    size_t bad = 0;
    for (size_t t = 0; t < dt->n_tri; t++) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        const double *a = xy + 2 * (size_t)v[0], *b = xy + 2 * (size_t)v[1],
                     *c = xy + 2 * (size_t)v[2];
        double cx, cy, h;
        if (cvt_linf_circumsquare(a, b, c, &cx, &cy, &h) == 0) continue;
        /* the region lies within [cx - h, cx + h] x [cy - h, cy + h] (for
         * a sliding family the box, narrower); rounding is covered by a
         * margin */
        double m = 1e-9 * (fabs(cx) + h + 1);
        double my = 1e-9 * (fabs(cy) + h + 1), ylo = cy - h - my, yhi = cy + h + my;
        size_t run_end = 0; /* the run of one x that k is in, when k < run_end */
        for (size_t k = lower_x(&o, cx - h - m); k < n; k++) {
            size_t i = o.ord[k];
            double x = xy[2 * i];
            if (x > cx + h + m) break;
            if (k >= run_end) {
                /* a new x: within its run (sorted by y), only the square's rows */
                run_end = past_x(&o, k, x);
                k = lower_y(&o, k, run_end, ylo);
                if (k == run_end) {
                    k--;
                    continue;
                }
                i = o.ord[k];
            }
            if (xy[2 * i + 1] > yhi) {
                k = run_end - 1;
                continue;
            }
            if (i == v[0] || i == v[1] || i == v[2] || dt->dup_of[i] != i) continue;
            if (cvt_insquare_strict(a, b, c, xy + 2 * i) > 0) {
                if (bad++ == 0)
                    fprintf(stderr, "  %s: triangle (%u %u %u) = (%.17g, %.17g) (%.17g, %.17g) "
                            "(%.17g, %.17g) holds point %zu (%.17g, %.17g)\n", name, v[0],
                            v[1], v[2], a[0], a[1], b[0], b[1], c[0], c[1], i, xy[2 * i],
                            xy[2 * i + 1]);
                break;
            }
        }
    }
    free(o.ord);
    return bad;
}

enum { KIND_VLINES, KIND_HLINES, KIND_BOTH, KIND_INT, KIND_GRIDLINES, N_KINDS };
static const char *kind_name[N_KINDS] = {"vertical lines", "horizontal lines",
                                         "both lines", "integer points",
                                         "lines at shared coordinates"};

/* Set `seed` of a kind: n points in xy. */
static void make_set(int kind, uint64_t seed, size_t n, double *xy)
{
    cvt_rng r;
    cvt_rng_seed(&r, 1000 * (uint64_t)kind + seed);
    size_t lines = 6 + cvt_rng_next(&r) % 10; /* 6..15 lines */
    if (kind == KIND_GRIDLINES) lines = 3 + seed % 3; /* 3..5 */
    double pos[16];
    for (size_t l = 0; l < lines; l++) pos[l] = cvt_rng_uniform(&r);
    size_t side = 20 + cvt_rng_next(&r) % 40; /* integer points: side^2 < 1.6 n */
    for (size_t i = 0; i < n; i++) {
        double line = pos[cvt_rng_next(&r) % lines], u = cvt_rng_uniform(&r);
        double *p = xy + 2 * i;
        switch (kind) {
        case KIND_VLINES: p[0] = line, p[1] = u; break;
        case KIND_HLINES: p[0] = u, p[1] = line; break;
        case KIND_BOTH:
        case KIND_GRIDLINES:
            if (i & 1) p[0] = line, p[1] = u;
            else p[0] = u, p[1] = line;
            break;
        default:
            p[0] = (double)(cvt_rng_next(&r) % side);
            p[1] = (double)(cvt_rng_next(&r) % side);
            break;
        }
    }
}

enum { SETS_PER_KIND = 8 };

static void test_stress(void)
{
    size_t total = 0, sets = 0, failing = 0;
    size_t per_kind[N_KINDS][2] = {{0}};
    for (int kind = 0; kind < N_KINDS; kind++)
        for (int seed = 1; seed <= SETS_PER_KIND; seed++)
            for (int turn = 0; turn < 2; turn++) {
                size_t n = 1000 + 400 * (size_t)seed;
                double *xy = malloc(2 * n * sizeof *xy);
                make_set(kind, (uint64_t)seed, n, xy);
                if (turn)
                    for (size_t i = 0; i < n; i++) {
                        double x = xy[2 * i];
                        xy[2 * i] = -xy[2 * i + 1], xy[2 * i + 1] = x;
                    }
                char name[80];
                snprintf(name, sizeof name, "%s seed %d%s (%zu points)", kind_name[kind], seed,
                         turn ? " turned" : "", n);
                cvt_dt dt, dt2;
                cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
                cvt_dt_init(&dt2, CVT_NORM_LINF, NULL);
                cvt_status s = cvt_dt_build(&dt, xy, n);
                CHECK_MSG(s == CVT_OK, "%s: %s", name, cvt_status_str(s));
                if (s == CVT_OK) {
                    char why[256] = "";
                    cvt_status c = cvt_dt_check(&dt, why, sizeof why);
                    CHECK_MSG(c == CVT_OK, "%s: %s", name, why);
                    size_t bad = holding(&dt, name, xy, n);
                    CHECK_MSG(!dt.stats.linf_unsettled, "%s: the settling pass stopped on a bound",
                              name);
                    total += bad, sets++;
                    failing += bad != 0;
                    per_kind[kind][turn] += bad;
                    CHECK_OK(cvt_dt_build(&dt2, xy, n));
                    CHECK_MSG(dt.n_tri == dt2.n_tri &&
                                  memcmp(dt.tri_v, dt2.tri_v,
                                         3 * (dt.n_tri + dt.n_ghost) * sizeof(cvt_idx)) == 0,
                              "%s: two builds differ", name);
                }
                cvt_dt_free(&dt);
                cvt_dt_free(&dt2);
                free(xy);
            }
    for (int kind = 0; kind < N_KINDS; kind++)
        fprintf(stderr, "  %s: %zu triangles hold a point (%zu turned)\n", kind_name[kind],
                per_kind[kind][0], per_kind[kind][1]);
    CHECK(sets == (size_t)N_KINDS * SETS_PER_KIND * 2);
    CHECK_MSG(total == 0, "%zu triangles in %zu of %zu sets hold a point strictly inside "
              "their conflict region", total, failing, sets);
}

/* The benchmark's hardest set, smaller: 5e4 points on ten vertical lines
 * (x = 0.05 + 0.1 k, y uniform).  Between two adjacent lines every
 * triangle joining them is good (a sliding square, whose region is the
 * bounding box, with the lines' points on its boundary), so a bad one is a
 * fan or a sheared strip.  Insertion left the seeds of those (a triangle
 * the shrunk cavity left out, still holding the point inserted) until it
 * flipped them away from the new fan (cvt_dt.c, linf_insert_flips):
 * 1258 bad triangles before that, which the settling pass could not
 * remove.  At 1e5 points (seed 2) the triangles left out away from the fan
 * kept 2013 until they were flipped from as well (linf_held_flips). */
static void ten_lines(size_t n, uint64_t seed)
{
    double *xy = malloc(2 * n * sizeof *xy);
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = 0.05 + 0.1 * (double)(cvt_rng_next(&r) % 10);
        xy[2 * i + 1] = cvt_rng_uniform(&r);
    }
    cvt_dt dt;
    cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
    CHECK_OK(cvt_dt_build(&dt, xy, n));
    char why[256] = "";
    CHECK_MSG(cvt_dt_check(&dt, why, sizeof why) == CVT_OK, "ten lines: %s", why);
    size_t bad = holding(&dt, "ten lines", xy, n);
    CHECK_MSG(bad == 0, "ten lines (%zu points): %zu triangles hold a point strictly inside "
              "their conflict region", n, bad);
    cvt_dt_free(&dt);
    free(xy);
}

/* Lines at shared coordinates, seed 63 turned (4200 points on three
 * vertical and three horizontal lines at the same three coordinates): the
 * settling pass ran out of its flip effort there (about 1.8e6 flips tried,
 * 2e8 units of work, where its constant parts allowed 1e5 and 1e8) and
 * left 55 triangles joining a point of one line across to the far line,
 * pinned by a third point on another line so that their square reaches
 * over the near points of the first one (locally every quadrilateral
 * ties). */
static double *gridlines_63(size_t *n)
{
    *n = 1000 + 400 * (63 % 8 + 1);
    double *xy = malloc(2 * *n * sizeof *xy);
    make_set(KIND_GRIDLINES, 63, *n, xy);
    for (size_t i = 0; i < *n; i++) {
        double x = xy[2 * i];
        xy[2 * i] = -xy[2 * i + 1], xy[2 * i + 1] = x;
    }
    return xy;
}

static void test_gridlines_63(void)
{
    size_t n;
    double *xy = gridlines_63(&n);
    cvt_dt dt;
    cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
    CHECK_OK(cvt_dt_build(&dt, xy, n));
    char why[256] = "";
    CHECK_MSG(cvt_dt_check(&dt, why, sizeof why) == CVT_OK, "grid lines 63: %s", why);
    size_t bad = holding(&dt, "grid lines seed 63 turned", xy, n);
    CHECK_MSG(bad == 0, "grid lines seed 63 turned: %zu triangles hold a point strictly "
              "inside their conflict region", bad);
    CHECK(!dt.stats.linf_unsettled);
    cvt_dt_free(&dt);
    free(xy);
}

/* The same set with the settling pass's bounds cut (cvt_dt.linf_effort):
 * it stops with triangles holding a point, and must say so
 * (stats.linf_unsettled, 1: a bound); the exact check (cvt_dt_check_squares) finds
 * the triangles the brute force does.  With the bounds raised it settles
 * as with the defaults. */
static void test_unsettled(void)
{
    size_t n;
    double *xy = gridlines_63(&n);
    const double efforts[] = {0.002, 0.01, 0.05, 4.0};
    for (size_t k = 0; k < sizeof efforts / sizeof *efforts; k++) {
        cvt_dt dt;
        cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
        dt.linf_effort = efforts[k];
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        char why[256] = "";
        CHECK_MSG(cvt_dt_check(&dt, why, sizeof why) == CVT_OK, "effort %g: %s", efforts[k], why);
        size_t bad = holding(&dt, "grid lines seed 63 turned, bounds cut", xy, n), held = 0;
        CHECK_OK(cvt_dt_check_squares(&dt, &held, NULL, why, sizeof why));
        fprintf(stderr, "  effort %g: %zu triangles hold a point, unsettled %d\n", efforts[k],
                bad, dt.stats.linf_unsettled);
        CHECK_MSG(held == bad, "effort %g: the check finds %zu, the brute force %zu", efforts[k],
                  held, bad);
        if (efforts[k] < 1) {
            CHECK_MSG(bad > 0, "effort %g: no triangle left holding a point (the set no longer "
                      "tests the flag)", efforts[k]);
            CHECK_MSG(dt.stats.linf_unsettled == 1, "effort %g: %zu triangles hold a point and the "
                      "build does not say so", efforts[k], bad);
        } else {
            CHECK(bad == 0 && !dt.stats.linf_unsettled);
        }
        cvt_dt_free(&dt);
    }
    free(xy);
}

/* Lines at shared coordinates, seeds 24 and 32, both ways: triangles
 * touching the hull held a point (5 and 1 of them, the second in both
 * turns) while the settling pass left such triangles out (they may fill
 * pockets the L-inf Delaunay graph leaves along the hull, where no
 * triangle can be empty); these could be emptied, and are. */
static void test_gridlines_hull(void)
{
    const int seeds[] = {24, 32};
    for (size_t k = 0; k < 2; k++)
        for (int turn = 0; turn < 2; turn++) {
            size_t n = 1000 + 400 * (size_t)(seeds[k] % 8 + 1);
            double *xy = malloc(2 * n * sizeof *xy);
            make_set(KIND_GRIDLINES, (uint64_t)seeds[k], n, xy);
            if (turn)
                for (size_t i = 0; i < n; i++) {
                    double x = xy[2 * i];
                    xy[2 * i] = -xy[2 * i + 1], xy[2 * i + 1] = x;
                }
            char name[80];
            snprintf(name, sizeof name, "grid lines seed %d%s", seeds[k], turn ? " turned" : "");
            cvt_dt dt;
            cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
            CHECK_OK(cvt_dt_build(&dt, xy, n));
            size_t bad = holding(&dt, name, xy, n), held = 1, on_hull = 1;
            char why[256] = "";
            CHECK_OK(cvt_dt_check_squares(&dt, &held, &on_hull, why, sizeof why));
            CHECK_MSG(bad == 0 && held == 0 && on_hull == 0 && !dt.stats.linf_unsettled,
                      "%s: %zu triangles hold a point (check: %zu, %zu on the hull; %s)", name,
                      bad, held, on_hull, why);
            cvt_dt_free(&dt);
            free(xy);
        }
}

/* Points on the two diagonals y = x and y = 1 - x, each x then moved by
 * up to 5e-13: near-ties (|dx| against |dy|) everywhere, and long
 * slivers across the empty triangles between the diagonals and the hull.
 * A fuzz of 300 such sets found 5 that kept triangles holding a point,
 * 25 in all, and none said so: the flipped triangles had not been
 * searched (cvt_dt.c, linf_settle's second look), and then 3 stayed that
 * no move could fix, until the points inside them were taken out and put
 * back (linf_reinsert).  Now none off the hull must hold a point, and no
 * build may end unsettled.  (A triangle touching the hull is left out
 * here: it may be unavoidable, cvt_dt_check_squares.) */
static void test_diagonals(void)
{
    const int seeds[] = {17, 80, 185, 200, 205, 3, 31, 99};
    size_t kept = 0, said = 0, reinserted = 0;
    for (size_t k = 0; k < sizeof seeds / sizeof *seeds; k++) {
        const int seed = seeds[k];
        size_t n = 1000 + (size_t)(seed * 37 % 3000);
        double *xy = malloc(2 * n * sizeof *xy);
        cvt_rng r;
        cvt_rng_seed(&r, (uint64_t)seed * 100 + 4);
        for (size_t i = 0; i < n; i++) {
            double t = cvt_rng_uniform(&r);
            double y = cvt_rng_next(&r) % 2 ? t : 1 - t;
            xy[2 * i] = t + 1e-12 * (cvt_rng_uniform(&r) - 0.5), xy[2 * i + 1] = y;
        }
        char name[64];
        snprintf(name, sizeof name, "diagonals seed %d (%zu points)", seed, n);
        cvt_dt dt;
        cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        char why[256] = "";
        CHECK_MSG(cvt_dt_check(&dt, why, sizeof why) == CVT_OK, "%s: %s", name, why);
        size_t held = 0, on_hull = 0, bad = holding(&dt, name, xy, n);
        CHECK_OK(cvt_dt_check_squares(&dt, &held, &on_hull, why, sizeof why));
        CHECK_MSG(held == bad, "%s: the check finds %zu, the brute force %zu", name, held, bad);
        CHECK_MSG(held == on_hull && !dt.stats.linf_unsettled, "%s: %zu triangles off the hull "
                  "hold a point (the build says %d)", name, held - on_hull, dt.stats.linf_unsettled);
        kept += held - on_hull, said += dt.stats.linf_unsettled != 0;
        reinserted += dt.stats.n_reinserted;
        cvt_dt_free(&dt);
        free(xy);
    }
    fprintf(stderr, "  %zu triangles off the hull hold a point; %zu builds say they stopped "
            "short; %zu points taken out and put back\n", kept, said, reinserted);
    CHECK_MSG(reinserted > 0, "no point was put back: the sets no longer test linf_reinsert");
}

static void test_ten_lines(void) { ten_lines(50000, 1); }

/* A rebuild of points on ten vertical lines, moved along their lines (x
 * kept): the flip passes run again on a structure whose build sorted the
 * points' coordinates for the settling pass's searches (cvt_dt.c,
 * linf_coords) and left the room, which a rebuild uses without allocating.
 * Empty squares afterwards, and two structures given the same build and
 * rebuild end with the same triangles. */
static void test_ten_lines_rebuild(void)
{
    size_t n = 20000;
    double *xy = malloc(2 * n * sizeof *xy);
    cvt_rng r;
    cvt_rng_seed(&r, 5);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = 0.05 + 0.1 * (double)(cvt_rng_next(&r) % 10);
        xy[2 * i + 1] = cvt_rng_uniform(&r);
    }
    cvt_dt a, b;
    cvt_dt_init(&a, CVT_NORM_LINF, NULL);
    cvt_dt_init(&b, CVT_NORM_LINF, NULL);
    CHECK_OK(cvt_dt_build(&a, xy, n));
    CHECK_OK(cvt_dt_build(&b, xy, n));
    for (size_t i = 0; i < n; i++) xy[2 * i + 1] += 2e-5 * (cvt_rng_uniform(&r) - 0.5);
    CHECK_OK(cvt_dt_rebuild(&a, xy));
    CHECK_OK(cvt_dt_rebuild(&b, xy));
    char why[256] = "";
    CHECK_MSG(cvt_dt_check(&a, why, sizeof why) == CVT_OK, "ten lines rebuilt: %s", why);
    size_t bad = holding(&a, "ten lines rebuilt", xy, n);
    CHECK_MSG(bad == 0, "ten lines rebuilt: %zu triangles hold a point strictly inside "
              "their conflict region", bad);
    CHECK(a.n_tri == b.n_tri && a.n_ghost == b.n_ghost);
    if (a.n_tri == b.n_tri && a.n_ghost == b.n_ghost) {
        size_t q = 3 * (a.n_tri + a.n_ghost);
        CHECK(memcmp(a.tri_v, b.tri_v, q * sizeof *a.tri_v) == 0);
        CHECK(memcmp(a.tri_adj, b.tri_adj, q * sizeof *a.tri_adj) == 0);
    }
    cvt_dt_free(&a);
    cvt_dt_free(&b);
    free(xy);
}
static void test_ten_lines_1e5(void) { ten_lines(100000, 2); }

int main(void)
{
    RUN(test_stress);
    RUN(test_gridlines_63);
    RUN(test_unsettled);
    RUN(test_gridlines_hull);
    RUN(test_diagonals);
    RUN(test_ten_lines);
    RUN(test_ten_lines_rebuild);
    RUN(test_ten_lines_1e5);
    return harness_summary("test_dt_linf_stress");
}
