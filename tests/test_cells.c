/* Tests of cvt_cells in both norms: the cells partition the domain (areas
 * add up, no overlaps), and the nearest-generator oracle: a random point of
 * the domain lies in the cell of its nearest generator in that norm, found
 * by brute force.  Fixtures: random points, integer grids (all the L-inf
 * diagonal ties), shared coordinates, staircases, two far clusters, three
 * points, generators on the domain boundary, and a convex polygon domain.
 * The L2 cells on threads (test_cells_l2_threads) must be the serial ones
 * bit for bit, out of memory too (test_cells_l2_threads_nomem). */
#include "cvt_cells.h"
#include "cvt_clip.h"
#include "harness.h"

#include <stdatomic.h>
#include <stdlib.h>

static double dist(cvt_norm norm, double dx, double dy)
{
    dx = fabs(dx), dy = fabs(dy);
    return norm == CVT_NORM_L2 ? sqrt(dx * dx + dy * dy) : (dx > dy ? dx : dy);
}

/* Crossing-number point-in-polygon; cells are simple polygons. */
static int in_poly(const double *x, const double *y, size_t n, double px, double py)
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

/* Distance from p to the polygon's boundary (to skip samples on it). */
static double boundary_dist(const double *x, const double *y, size_t n, double px, double py)
{
    double best = INFINITY;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
        double ex = x[i] - x[j], ey = y[i] - y[j];
        double l2 = ex * ex + ey * ey;
        double t = l2 > 0 ? ((px - x[j]) * ex + (py - y[j]) * ey) / l2 : 0;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double dx = px - (x[j] + t * ex), dy = py - (y[j] + t * ey);
        double d = sqrt(dx * dx + dy * dy);
        if (d < best) best = d;
    }
    return best;
}

typedef struct {
    int ok;
    size_t samples_checked;
} oracle_result;

/* The full check of one point set: build, partition, oracle. */
static void check_cells(const char *name, cvt_norm norm, const double *xy, size_t n,
                        const cvt_domain *dom, size_t samples, uint64_t seed)
{
    cvt_dt dt;
    cvt_cells c;
    cvt_dt_init(&dt, norm, NULL);
    cvt_cells_init(&c, NULL);
    cvt_status s = cvt_dt_build(&dt, xy, n);
    CHECK_MSG(s == CVT_OK, "%s: triangulation: %s", name, cvt_status_str(s));
    if (s == CVT_OK) s = cvt_cells_build(&dt, dom, &c);
    CHECK_MSG(s == CVT_OK, "%s: cells: %s %s", name, cvt_status_str(s), cvt_last_internal_error());
    if (s != CVT_OK) goto out;
    CHECK(c.n == n);
    /* each cell: counter-clockwise, contains its generator (closed) */
    cvt_ksum total = {0, 0};
    double diam = fmax(dom->xmax - dom->xmin, dom->ymax - dom->ymin);
    for (size_t i = 0; i < n; i++) {
        size_t k0 = c.start[i], k = c.start[i + 1] - k0;
        if (dt.dup_of[i] != i) {
            CHECK(k == 0);
            continue;
        }
        CHECK_MSG(k >= 3, "%s: cell %zu has %zu vertices", name, i, k);
        if (k < 3) continue;
        double a = cvt_clip_area(c.vx + k0, c.vy + k0, k);
        CHECK_MSG(a > 0, "%s: cell %zu area %g", name, i, a);
        cvt_ksum_add(&total, a);
        /* star-shaped about the generator: every fan triangle is CCW */
        for (size_t q = 0; q < k; q++) {
            size_t r = (q + 1) % k;
            double ux = c.vx[k0 + q] - xy[2 * i], uy = c.vy[k0 + q] - xy[2 * i + 1];
            double wx = c.vx[k0 + r] - xy[2 * i], wy = c.vy[k0 + r] - xy[2 * i + 1];
            CHECK_MSG(ux * wy - uy * wx >= -1e-12 * diam * diam, "%s: cell %zu not star-shaped "
                      "about its generator at vertex %zu", name, i, q);
        }
    }
    CHECK_MSG(fabs(cvt_ksum_get(&total) - dom->area) <= 1e-12 * dom->area,
              "%s: cell areas add up to %.17g, domain %.17g", name, cvt_ksum_get(&total), dom->area);

    /* nearest-generator oracle; also: no sample lies in two cells */
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    size_t bad = 0, overlap = 0, checked = 0;
    for (size_t q = 0; q < samples; q++) {
        double px = dom->xmin + (dom->xmax - dom->xmin) * cvt_rng_uniform(&r);
        double py = dom->ymin + (dom->ymax - dom->ymin) * cvt_rng_uniform(&r);
        double pp[2] = {px, py};
        if (!cvt_domain_contains(dom, pp)) continue;
        size_t best = 0;
        double bd = INFINITY, second = INFINITY;
        for (size_t i = 0; i < n; i++) {
            if (dt.dup_of[i] != i) continue;
            double d = dist(norm, px - xy[2 * i], py - xy[2 * i + 1]);
            if (d < bd) second = bd, bd = d, best = i;
            else if (d < second) second = d;
        }
        /* a tie within 1e-12: the sample is on a bisector */
        if (second - bd <= 1e-12 * diam) continue;
        size_t k0 = c.start[best], k = c.start[best + 1] - k0;
        if (boundary_dist(c.vx + k0, c.vy + k0, k, px, py) <= 1e-12 * diam) continue;
        checked++;
        if (!in_poly(c.vx + k0, c.vy + k0, k, px, py)) {
            if (bad++ < 3)
                fprintf(stderr, "  %s: (%.17g, %.17g) is nearest to %zu but not in its cell\n",
                        name, px, py, best);
        }
        /* overlap: check every cell for small sets, else a sample of them */
        if (n <= 400 || q % 64 == 0) {
            size_t in = 0;
            for (size_t i = 0; i < n; i++) {
                size_t j0 = c.start[i], m = c.start[i + 1] - j0;
                if (m >= 3 && in_poly(c.vx + j0, c.vy + j0, m, px, py) &&
                    boundary_dist(c.vx + j0, c.vy + j0, m, px, py) > 1e-12 * diam)
                    in++;
            }
            if (in > 1) overlap++;
        }
    }
    CHECK_MSG(bad == 0, "%s: %zu of %zu samples outside their nearest generator's cell",
              name, bad, checked);
    CHECK_MSG(overlap == 0, "%s: %zu samples in two cells", name, overlap);
    CHECK_MSG(checked > samples / 2, "%s: only %zu samples checked", name, checked);
out:
    cvt_cells_free(&c);
    cvt_dt_free(&dt);
}

static double *rand_in_box(size_t n, uint64_t seed, double x0, double y0, double x1, double y1)
{
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    double *xy = malloc(2 * n * sizeof *xy);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = x0 + (x1 - x0) * cvt_rng_uniform(&r);
        xy[2 * i + 1] = y0 + (y1 - y0) * cvt_rng_uniform(&r);
    }
    return xy;
}

static void fixtures(cvt_norm norm)
{
    const char *nm = norm == CVT_NORM_L2 ? "L2" : "Linf";
    char name[128];
    cvt_domain unit, box;
    cvt_domain_init(&unit, NULL);
    cvt_domain_init(&box, NULL);
    CHECK_OK(cvt_domain_box(&unit, 0, 0, 1, 1));
    CHECK_OK(cvt_domain_box(&box, -3, 2, 5, 3));

    for (uint64_t seed = 1; seed <= 2; seed++) {
        double *xy = rand_in_box(1000, seed, 0, 0, 1, 1);
        snprintf(name, sizeof name, "%s random 1000 seed %d", nm, (int)seed);
        check_cells(name, norm, xy, 1000, &unit, 100000, seed);
        free(xy);
    }
    double *xy = rand_in_box(300, 3, -3, 2, 5, 3);
    snprintf(name, sizeof name, "%s random in a flat box", nm);
    check_cells(name, norm, xy, 300, &box, 50000, 3);
    free(xy);

    /* integer grid (scaled into the unit square), ties everywhere */
    size_t m = 12, n = m * m;
    xy = malloc(2 * n * sizeof *xy);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = (0.5 + (double)(i % m)) / (double)m;
        xy[2 * i + 1] = (0.5 + (double)(i / m)) / (double)m;
    }
    snprintf(name, sizeof name, "%s grid 12x12", nm);
    check_cells(name, norm, xy, n, &unit, 50000, 4);
    /* a grid with rows shifted by half a step: diagonal neighbours */
    for (size_t i = 0; i < n; i++)
        if ((i / m) % 2) xy[2 * i] -= 0.5 / (double)m;
    snprintf(name, sizeof name, "%s shifted grid", nm);
    check_cells(name, norm, xy, n, &unit, 50000, 5);
    free(xy);

    /* points sharing x or y coordinates */
    n = 200;
    xy = rand_in_box(n, 6, 0, 0, 1, 1);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = 0.05 + 0.1 * (double)(int)(xy[2 * i] * 10);
        if (i % 3 == 0) xy[2 * i + 1] = 0.05 + 0.1 * (double)(int)(xy[2 * i + 1] * 10);
    }
    snprintf(name, sizeof name, "%s shared coordinates", nm);
    check_cells(name, norm, xy, n, &unit, 50000, 7);
    free(xy);

    /* staircases: monotone in both x and y */
    double stair[2 * 9];
    for (int i = 0; i < 9; i++) stair[2 * i] = 0.1 + 0.1 * i, stair[2 * i + 1] = 0.05 + 0.11 * i;
    snprintf(name, sizeof name, "%s staircase", nm);
    check_cells(name, norm, stair, 9, &unit, 50000, 8);

    /* two tight clusters far apart */
    n = 200;
    xy = rand_in_box(n, 9, 0.0, 0.0, 0.01, 0.01);
    for (size_t i = n / 2; i < n; i++) xy[2 * i] += 0.985, xy[2 * i + 1] += 0.985;
    snprintf(name, sizeof name, "%s two clusters", nm);
    check_cells(name, norm, xy, n, &unit, 50000, 10);
    free(xy);

    /* three points */
    double three[6] = {0.2, 0.3, 0.7, 0.4, 0.4, 0.9};
    snprintf(name, sizeof name, "%s three points", nm);
    check_cells(name, norm, three, 3, &unit, 50000, 11);

    /* generators on the domain boundary, corners included */
    n = 0;
    xy = malloc(2 * 100 * sizeof *xy);
    for (int i = 0; i <= 10; i++) {
        xy[2 * n] = 0.1 * i, xy[2 * n + 1] = 0.0, n++;
        xy[2 * n] = 0.1 * i, xy[2 * n + 1] = 1.0, n++;
        if (i > 0 && i < 10) {
            xy[2 * n] = 0.0, xy[2 * n + 1] = 0.1 * i, n++;
            xy[2 * n] = 1.0, xy[2 * n + 1] = 0.1 * i, n++;
        }
    }
    xy[2 * n] = 0.5, xy[2 * n + 1] = 0.45, n++;
    snprintf(name, sizeof name, "%s boundary generators", nm);
    check_cells(name, norm, xy, n, &unit, 50000, 12);
    free(xy);

    /* a convex polygon domain (a hexagon) */
    double hex[12];
    for (int k = 0; k < 6; k++) {
        hex[2 * k] = cos(k * 3.14159265358979323846 / 3);
        hex[2 * k + 1] = sin(k * 3.14159265358979323846 / 3);
    }
    const double *loops[1] = {hex};
    size_t counts[1] = {6};
    cvt_domain hx;
    cvt_domain_init(&hx, NULL);
    CHECK_OK(cvt_domain_polygon(&hx, 1, loops, counts, NULL, NULL));
    n = 0;
    xy = malloc(2 * 600 * sizeof *xy);
    cvt_rng r;
    cvt_rng_seed(&r, 13);
    while (n < 500) {
        double p[2] = {2 * cvt_rng_uniform(&r) - 1, 2 * cvt_rng_uniform(&r) - 1};
        if (cvt_domain_contains(&hx, p)) xy[2 * n] = p[0], xy[2 * n + 1] = p[1], n++;
    }
    snprintf(name, sizeof name, "%s hexagon domain", nm);
    check_cells(name, norm, xy, n, &hx, 50000, 14);
    free(xy);
    cvt_domain_free(&hx);
    cvt_domain_free(&unit);
    cvt_domain_free(&box);
}

/* Points in a random order (Fisher-Yates with the library's generator). */
static void shuffle(double *xy, size_t n, uint64_t seed)
{
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    for (size_t i = n - 1; i > 0; i--) {
        size_t j = (size_t)(cvt_rng_uniform(&r) * (double)(i + 1));
        if (j > i) j = i;
        double x = xy[2 * i], y = xy[2 * i + 1];
        xy[2 * i] = xy[2 * j], xy[2 * i + 1] = xy[2 * j + 1];
        xy[2 * j] = x, xy[2 * j + 1] = y;
    }
}

/* Randomly numbered generators take another way through cvt_cells (made in
 * the triangulation's order and written to rows laid out beforehand, with
 * a second try when cocircular generators repeat a Voronoi vertex): the
 * full check on such sets, cocircular and with duplicates. */
static void test_cells_l2_random_numbering(void)
{
    cvt_domain unit;
    cvt_domain_init(&unit, NULL);
    CHECK_OK(cvt_domain_box(&unit, 0, 0, 1, 1));
    size_t m = 40, n = m * m;
    double *xy = malloc(2 * n * sizeof *xy);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = (0.5 + (double)(i % m)) / (double)m;
        xy[2 * i + 1] = (0.5 + (double)(i / m)) / (double)m;
    }
    shuffle(xy, n, 21);
    check_cells("L2 shuffled grid 40x40", CVT_NORM_L2, xy, n, &unit, 50000, 22);
    /* one generator in ten a copy of another */
    cvt_rng r;
    cvt_rng_seed(&r, 23);
    for (size_t q = 0; q < n / 10; q++) {
        size_t a = (size_t)(cvt_rng_uniform(&r) * (double)n) % n;
        size_t b = (size_t)(cvt_rng_uniform(&r) * (double)n) % n;
        xy[2 * a] = xy[2 * b], xy[2 * a + 1] = xy[2 * b + 1];
    }
    check_cells("L2 shuffled grid with duplicates", CVT_NORM_L2, xy, n, &unit, 50000, 24);
    free(xy);
    xy = rand_in_box(3000, 25, 0, 0, 1, 1);
    for (size_t q = 0; q < 300; q++) {
        size_t a = (size_t)(cvt_rng_uniform(&r) * 3000.0) % 3000;
        size_t b = (size_t)(cvt_rng_uniform(&r) * 3000.0) % 3000;
        xy[2 * a] = xy[2 * b], xy[2 * a + 1] = xy[2 * b + 1];
    }
    check_cells("L2 random 3000 with duplicates", CVT_NORM_L2, xy, 3000, &unit, 50000, 26);
    free(xy);
    /* a generator with 300 Delaunay neighbours (row lengths past a byte):
     * the centre of a circle of points, with random points around them */
    n = 500;
    xy = malloc(2 * n * sizeof *xy);
    xy[0] = 0.5, xy[1] = 0.5;
    for (size_t q = 1; q <= 300; q++) {
        double a = 2 * 3.14159265358979323846 * (double)q / 300.0;
        xy[2 * q] = 0.5 + 0.3 * cos(a), xy[2 * q + 1] = 0.5 + 0.3 * sin(a);
    }
    for (size_t q = 301; q < n;) {
        double x = cvt_rng_uniform(&r), y = cvt_rng_uniform(&r);
        if (hypot(x - 0.5, y - 0.5) < 0.35) continue;
        xy[2 * q] = x, xy[2 * q + 1] = y, q++;
    }
    shuffle(xy, n, 29);
    check_cells("L2 a cell of 300 vertices", CVT_NORM_L2, xy, n, &unit, 50000, 30);
    free(xy);
    cvt_domain_free(&unit);
}

/* Are polygons a and b (k vertices each) the same up to where they start,
 * to within tol in each coordinate? */
static int same_cycle(const double *ax, const double *ay, const double *bx, const double *by,
                      size_t k, double tol)
{
    for (size_t s = 0; s < k; s++) {
        size_t q = 0;
        while (q < k && fabs(ax[q] - bx[(q + s) % k]) <= tol && fabs(ay[q] - by[(q + s) % k]) <= tol)
            q++;
        if (q == k) return 1;
    }
    return 0;
}

/* One point set numbered two ways, randomly and along strips (so the cells
 * are built one way and the other): each point gets the same cell, vertex
 * for vertex, to rounding. */
static void compare_numberings(const char *name, const double *xy, size_t n,
                               const cvt_domain *dom)
{
    /* the strip order: rows of about sqrt(n) points, alternately left to
     * right and right to left; p[j] is the random index of point j */
    size_t rows = (size_t)sqrt((double)n) + 1, *p = malloc(n * sizeof *p);
    double *key = malloc(n * sizeof *key), *sxy = malloc(2 * n * sizeof *sxy);
    double h = (dom->ymax - dom->ymin) / (double)rows, w = dom->xmax - dom->xmin;
    for (size_t i = 0; i < n; i++) {
        double row = floor((xy[2 * i + 1] - dom->ymin) / h);
        double x = (xy[2 * i] - dom->xmin) / w;
        key[i] = row * 4 + ((size_t)row % 2 ? 2 - x : 1 + x);
        p[i] = i;
    }
    for (size_t i = 1; i < n; i++) /* insertion sort by key */
        for (size_t j = i; j > 0 && key[p[j - 1]] > key[p[j]]; j--) {
            size_t t = p[j];
            p[j] = p[j - 1], p[j - 1] = t;
        }
    for (size_t j = 0; j < n; j++) sxy[2 * j] = xy[2 * p[j]], sxy[2 * j + 1] = xy[2 * p[j] + 1];
    cvt_dt da, db;
    cvt_cells ca, cb;
    cvt_dt_init(&da, CVT_NORM_L2, NULL);
    cvt_dt_init(&db, CVT_NORM_L2, NULL);
    cvt_cells_init(&ca, NULL);
    cvt_cells_init(&cb, NULL);
    CHECK_OK(cvt_dt_build(&da, xy, n));
    CHECK_OK(cvt_dt_build(&db, sxy, n));
    CHECK_OK(cvt_cells_build(&da, dom, &ca));
    CHECK_OK(cvt_cells_build(&db, dom, &cb));
    double tol = 1e-12 * fmax(w, dom->ymax - dom->ymin);
    size_t bad = 0;
    for (size_t j = 0; j < n && ca.n == n && cb.n == n; j++) {
        size_t i = p[j], a0 = ca.start[i], b0 = cb.start[j], k = ca.start[i + 1] - a0;
        if (cb.start[j + 1] - b0 != k ||
            !same_cycle(ca.vx + a0, ca.vy + a0, cb.vx + b0, cb.vy + b0, k, tol)) {
            if (bad++ < 3)
                fprintf(stderr, "  %s: point %zu (%zu numbered randomly) has cells of %zu and %zu "
                        "vertices that differ\n", name, j, i, (size_t)(cb.start[j + 1] - b0), k);
        }
    }
    CHECK_MSG(bad == 0, "%s: %zu of %zu cells depend on the numbering", name, bad, n);
    CHECK(ca.start[n] == cb.start[n] && ca.n_clipped == cb.n_clipped);
    cvt_cells_free(&ca);
    cvt_cells_free(&cb);
    cvt_dt_free(&da);
    cvt_dt_free(&db);
    free(p);
    free(key);
    free(sxy);
}

static void test_cells_l2_numbering(void)
{
    cvt_domain unit;
    cvt_domain_init(&unit, NULL);
    CHECK_OK(cvt_domain_box(&unit, 0, 0, 1, 1));
    double *xy = rand_in_box(20000, 27, 0, 0, 1, 1);
    compare_numberings("L2 random 20000", xy, 20000, &unit);
    free(xy);
    size_t m = 60, n = m * m;
    xy = malloc(2 * n * sizeof *xy);
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = (0.5 + (double)(i % m)) / (double)m;
        xy[2 * i + 1] = (0.5 + (double)(i / m)) / (double)m;
    }
    shuffle(xy, n, 28);
    compare_numberings("L2 grid 60x60", xy, n, &unit);
    free(xy);
    cvt_domain_free(&unit);
}

static void test_cells_l2(void) { fixtures(CVT_NORM_L2); }
static void test_cells_linf(void) { fixtures(CVT_NORM_LINF); }

/* Rebuilding cells for moved points reuses the buffers. */
static void test_reuse(void)
{
    cvt_domain unit;
    cvt_domain_init(&unit, NULL);
    CHECK_OK(cvt_domain_box(&unit, 0, 0, 1, 1));
    double *xy = rand_in_box(2000, 15, 0, 0, 1, 1);
    cvt_dt dt;
    cvt_cells c;
    cvt_dt_init(&dt, CVT_NORM_L2, NULL);
    cvt_cells_init(&c, NULL);
    CHECK_OK(cvt_dt_build(&dt, xy, 2000));
    CHECK_OK(cvt_cells_build(&dt, &unit, &c));
    double *vx = c.vx;
    size_t cap = c.cap_v;
    for (int round = 0; round < 3; round++) {
        for (size_t i = 0; i < 4000; i++) xy[i] = 0.999 * xy[i] + 0.0005;
        CHECK_OK(cvt_dt_rebuild(&dt, xy));
        CHECK_OK(cvt_cells_build(&dt, &unit, &c));
    }
    CHECK(c.vx == vx && c.cap_v == cap);
    cvt_cells_free(&c);
    cvt_dt_free(&dt);
    cvt_domain_free(&unit);
    free(xy);
}

/* Points numbered along strips: rows of about sqrt(n) points, alternately
 * left to right and right to left (a curve through the set), in place. */
typedef struct keyed {
    double key;
    size_t i;
} keyed;

static int cmp_key(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    return (x->key > y->key) - (x->key < y->key);
}

static void number_along_rows(double *xy, size_t n, const cvt_domain *dom)
{
    size_t rows = (size_t)sqrt((double)n) + 1;
    keyed *k = malloc(n * sizeof *k);
    double *tmp = malloc(2 * n * sizeof *tmp);
    double h = (dom->ymax - dom->ymin) / (double)rows, w = dom->xmax - dom->xmin;
    for (size_t i = 0; i < n; i++) {
        double row = floor((xy[2 * i + 1] - dom->ymin) / h);
        double x = (xy[2 * i] - dom->xmin) / w;
        k[i].key = row * 4 + ((size_t)row % 2 ? 2 - x : 1 + x), k[i].i = i;
    }
    qsort(k, n, sizeof *k, cmp_key);
    for (size_t j = 0; j < n; j++) tmp[2 * j] = xy[2 * k[j].i], tmp[2 * j + 1] = xy[2 * k[j].i + 1];
    memcpy(xy, tmp, 2 * n * sizeof *xy);
    free(tmp);
    free(k);
}

static int same_cells(const cvt_cells *a, const cvt_cells *b, size_t n)
{
    return a->n == n && b->n == n && a->start[n] == b->start[n] &&
           !memcmp(a->start, b->start, (n + 1) * sizeof *a->start) &&
           !memcmp(a->vx, b->vx, a->start[n] * sizeof *a->vx) &&
           !memcmp(a->vy, b->vy, a->start[n] * sizeof *a->vy) && a->n_clipped == b->n_clipped;
}

/* The sets of test_cells_l2_threads: set k into xy (room for 40000
 * points), its domain (the unit square or the hexagon hex), its name. */
enum { THREAD_SETS = 13, THREAD_ROOM = 40000 };

static size_t l2_thread_set(int k, double *xy, const cvt_domain *unit, const cvt_domain *hex,
                            const cvt_domain **dom, char *name, size_t len)
{
    cvt_rng r;
    cvt_rng_seed(&r, 900 + (uint64_t)k);
    size_t n = 0;
    *dom = unit;
    switch (k) {
    case 0: /* numbered at random: counted rows, made in insertion order */
    case 1: /* numbered along rows: made in pieces, joined */
        n = 40000;
        for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&r);
        if (k == 1) number_along_rows(xy, n, unit);
        snprintf(name, len, "random %zu%s", n, k ? " along rows" : "");
        break;
    case 2: /* jittered grid numbered along its rows */
        n = 200 * 200;
        for (size_t i = 0; i < n; i++) {
            size_t x = i % 200, y = i / 200;
            if (y % 2) x = 199 - x;
            xy[2 * i] = ((double)x + 0.5 + 0.3 * (cvt_rng_uniform(&r) - 0.5)) / 200;
            xy[2 * i + 1] = ((double)y + 0.5 + 0.3 * (cvt_rng_uniform(&r) - 0.5)) / 200;
        }
        snprintf(name, len, "jittered grid 200x200");
        break;
    case 3: /* an integer lattice, four cocircular points everywhere: the
             * serial build's short rows (random numbering), closed up */
    case 4: /* the same numbered along its rows */
        n = 150 * 150;
        for (size_t i = 0; i < n; i++)
            xy[2 * i] = (0.5 + (double)(i % 150)) / 150, xy[2 * i + 1] = (0.5 + (double)(i / 150)) / 150;
        if (k == 3) shuffle(xy, n, 31);
        snprintf(name, len, "lattice 150x150%s", k == 3 ? " shuffled" : "");
        break;
    case 5: /* two tight clusters, one after the other */
    case 6: /* the same shuffled */
        n = 20000;
        for (size_t i = 0; i < n; i++) {
            double o = i < n / 2 ? 0.1 : 0.8;
            xy[2 * i] = o + 1e-3 * cvt_rng_uniform(&r), xy[2 * i + 1] = o + 1e-3 * cvt_rng_uniform(&r);
        }
        if (k == 6) shuffle(xy, n, 32);
        snprintf(name, len, "two clusters of %zu%s", n / 2, k == 6 ? " shuffled" : "");
        break;
    case 7: /* ten vertical lines, numbered across them */
        n = 20000;
        for (size_t i = 0; i < n; i++)
            xy[2 * i] = 0.05 + 0.1 * (double)(i % 10), xy[2 * i + 1] = cvt_rng_uniform(&r);
        snprintf(name, len, "ten lines of %zu", n / 10);
        break;
    case 8: /* generators on the domain boundary (corners too), and inside */
    case 9: /* the same numbered along rows */
        for (int q = 0; q <= 500; q++) {
            double t = q / 500.0;
            xy[2 * n] = t, xy[2 * n + 1] = 0, n++;
            xy[2 * n] = t, xy[2 * n + 1] = 1, n++;
            if (q > 0 && q < 500) {
                xy[2 * n] = 0, xy[2 * n + 1] = t, n++;
                xy[2 * n] = 1, xy[2 * n + 1] = t, n++;
            }
        }
        while (n < 12000) xy[2 * n] = cvt_rng_uniform(&r), xy[2 * n + 1] = cvt_rng_uniform(&r), n++;
        shuffle(xy, n, 33);
        if (k == 9) number_along_rows(xy, n, unit);
        snprintf(name, len, "%zu with 2000 on the boundary%s", n, k == 9 ? " along rows" : "");
        break;
    case 10: /* a hexagon domain, numbered at random */
    case 11: /* ... and along rows */
        *dom = hex;
        while (n < 30000) {
            double p[2] = {2 * cvt_rng_uniform(&r) - 1, 2 * cvt_rng_uniform(&r) - 1};
            if (cvt_domain_contains(hex, p)) xy[2 * n] = p[0], xy[2 * n + 1] = p[1], n++;
        }
        if (k == 11) number_along_rows(xy, n, hex);
        snprintf(name, len, "hexagon, %zu%s", n, k == 11 ? " along rows" : "");
        break;
    default: /* random with one generator in ten a copy of another */
        n = 10000;
        for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&r);
        for (size_t q = 0; q < n / 10; q++) {
            size_t a = (size_t)(cvt_rng_uniform(&r) * (double)n) % n;
            size_t b = (size_t)(cvt_rng_uniform(&r) * (double)n) % n;
            xy[2 * a] = xy[2 * b], xy[2 * a + 1] = xy[2 * b + 1];
        }
        snprintf(name, len, "random %zu with duplicates", n);
        break;
    }
    return n;
}

static double hex_area(void) { return 1.5 * sqrt(3.0); }

static void make_hexagon(cvt_domain *hx)
{
    double hex[12];
    for (int k = 0; k < 6; k++) {
        hex[2 * k] = cos(k * 3.14159265358979323846 / 3);
        hex[2 * k + 1] = sin(k * 3.14159265358979323846 / 3);
    }
    const double *loops[1] = {hex};
    size_t counts[1] = {6};
    cvt_domain_init(hx, NULL);
    CHECK_OK(cvt_domain_polygon(hx, 1, loops, counts, NULL, NULL));
}

/* Every set built in the calling thread, and then on 2, 3 and 5 threads
 * (the last one twice, its buffers reused), must give the same rows and
 * vertices, bit for bit; the serial cells' areas add up to the domain's.
 * The sets take every way of both builds: random numberings (rows
 * counted over the triangles, on threads each thread's counts added up;
 * cells made on the side and copied; short rows closed up on the
 * shuffled lattice), numberings along a curve (on threads made in pieces,
 * joined), duplicates, clipped cells on the boundary, a polygon domain. */
static void test_cells_l2_threads(void)
{
    double *xy = malloc(2 * THREAD_ROOM * sizeof *xy);
    cvt_domain unit, hex;
    cvt_domain_init(&unit, NULL);
    CHECK_OK(cvt_domain_box(&unit, 0, 0, 1, 1));
    make_hexagon(&hex);
    for (int k = 0; k < THREAD_SETS; k++) {
        char name[64];
        const cvt_domain *dom;
        size_t n = l2_thread_set(k, xy, &unit, &hex, &dom, name, sizeof name);
        cvt_dt dt;
        cvt_cells one, many;
        cvt_dt_init(&dt, CVT_NORM_L2, NULL);
        cvt_cells_init(&one, NULL);
        cvt_cells_init(&many, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        CHECK_OK(cvt_cells_build(&dt, dom, &one));
        cvt_ksum total = {0, 0};
        size_t dups = 0;
        for (size_t i = 0; i < n; i++) {
            size_t a0 = one.start[i], an = one.start[i + 1] - a0;
            if (an) cvt_ksum_add(&total, cvt_clip_area(one.vx + a0, one.vy + a0, an));
            dups += dt.dup_of[i] != i;
        }
        double want = dom == &hex ? hex_area() : 1.0, sum = cvt_ksum_get(&total);
        CHECK_MSG(fabs(sum - want) <= 1e-12 * want, "%s: the cells' areas add up to %.17g, not %.17g",
                  name, sum, want);
        int differ = 0;
        const int counts[] = {2, 3, 5, 5};
        for (int q = 0; q < 4; q++) {
            CHECK_OK(cvt_cells_set_threads(&many, counts[q]));
            cvt_status s = cvt_cells_build(&dt, dom, &many);
            CHECK_MSG(s == CVT_OK, "%s, %d threads: %s (%s)", name, counts[q], cvt_status_str(s),
                      s == CVT_ERR_INTERNAL ? cvt_last_internal_error() : "");
            int same = s == CVT_OK && same_cells(&one, &many, n);
            CHECK_MSG(same, "%s: %d threads give other cells", name, counts[q]);
            differ += !same;
        }
        fprintf(stderr, "  %s: %u vertices, %zu clipped, %zu duplicates, %s on 2, 3, 5 threads\n",
                name, one.start[n], one.n_clipped, dups, differ ? "OTHER CELLS" : "the same cells");
        cvt_cells_free(&one);
        cvt_cells_free(&many);
        cvt_dt_free(&dt);
    }
    /* below the threaded size the build stays serial: the same cells */
    {
        size_t n = 500;
        for (size_t i = 0; i < 2 * n; i++) xy[i] = (double)((i * 7919) % 1009) / 1009.0 * 0.998 + 0.001;
        cvt_dt dt;
        cvt_cells one, many;
        cvt_dt_init(&dt, CVT_NORM_L2, NULL);
        cvt_cells_init(&one, NULL);
        cvt_cells_init(&many, NULL);
        CHECK_OK(cvt_dt_build(&dt, xy, n));
        CHECK_OK(cvt_cells_build(&dt, &unit, &one));
        CHECK_OK(cvt_cells_set_threads(&many, 3));
        CHECK_OK(cvt_cells_build(&dt, &unit, &many));
        CHECK(same_cells(&one, &many, n));
        cvt_cells_free(&one);
        cvt_cells_free(&many);
        cvt_dt_free(&dt);
    }
    cvt_domain_free(&hex);
    cvt_domain_free(&unit);
    free(xy);
}

/* Out of memory on 3 threads: the k-th allocation of setting the threads
 * up and of two builds fails, for every k until none does; each call then
 * answers CVT_ERR_NOMEM or succeeds with the serial cells, and nothing is
 * left allocated after cvt_cells_free.  Both threaded ways: numbered at
 * random (counted rows) and along rows (joined). */
static void test_cells_l2_threads_nomem(void)
{
    const size_t n = 6000;
    double *xy = malloc(2 * n * sizeof *xy);
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_rng r;
    cvt_rng_seed(&r, 950);
    for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&r);
    for (int way = 0; way < 2; way++) {
        if (way == 1) number_along_rows(xy, n, &dom);
        cvt_dt dt;
        cvt_cells one;
        cvt_dt_init(&dt, CVT_NORM_L2, NULL);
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
            done = ok && atomic_load(&f.calls) <= k;
            cvt_cells_free(&c);
            CHECK_MSG(atomic_load(&f.live) == 0, "%s, allocation %ld failing: %ld blocks left",
                      way ? "along rows" : "at random", k, (long)atomic_load(&f.live));
        }
        CHECK_MSG(done, "still failing after %ld allocations", k);
        CHECK_MSG(bad == 0, "%d builds gave another status or other cells", bad);
        fprintf(stderr, "  %s: every one of the first %ld allocations failed in turn\n",
                way ? "along rows" : "at random", k - 1);
        cvt_cells_free(&one);
        cvt_dt_free(&dt);
    }
    cvt_domain_free(&dom);
    free(xy);
}

int main(void)
{
    RUN(test_cells_l2);
    RUN(test_cells_linf);
    RUN(test_cells_l2_random_numbering);
    RUN(test_cells_l2_numbering);
    RUN(test_reuse);
    RUN(test_cells_l2_threads);
    RUN(test_cells_l2_threads_nomem);
    return harness_summary("test_cells");
}
