/* Tests of the Lloyd engine against known constants and properties:
 * - L2, uniform density, unit square, N = 1000, 500 iterations: the energy
 *   never increases, and E*N/|Omega|^2 ends within 2% of the hexagonal
 *   constant 2G = 5/(18 sqrt 3) (Fejes Toth; boundary cells keep it ~1.3%
 *   above at this N);
 * - L-inf, uniform, N = k^2: the generators align; measure: the share of
 *   cells that are nearly axis-aligned rectangles (cell area >= 90% of the
 *   area of its axis-aligned bounding box; a regular hexagon has 75%) must
 *   exceed 70%, while the L2 CVT of the same start stays below 10%;
 * - non-uniform density: cell sizes follow h (the CVT's cells have diameter
 *   ~ rho^(-1/4) = h), so mass_i * h(x_i)^2 equalises, and the mass spread
 *   shrinks from the random start;
 * - determinism: the same seed gives identical generators;
 * - the L-inf energy: off in the loop by default (NaN, and the generators do
 *   not depend on it), and cvt_lloyd_energy of the final generators equals
 *   what the next iteration measures with it on;
 * - no allocation after the first iteration (counting allocator). */
#include "cvt_lloyd.h"
#include "cvt_clip.h"
#include "harness.h"

#include <stdatomic.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double TWO_G = 5.0 / (18.0 * 1.7320508075688772935);

typedef struct {
    double prev;
    int increases;
    double worst_increase;
} mono;

static int track(void *ctx, const cvt_iter_info *it)
{
    mono *m = ctx;
    if (it->iter > 1 && it->energy > m->prev) {
        m->increases++;
        double rel = (it->energy - m->prev) / m->prev;
        if (rel > m->worst_increase) m->worst_increase = rel;
    }
    m->prev = it->energy;
    return 0;
}

static cvt_lloyd *make(cvt_params *p, cvt_domain *dom, cvt_density **rho, const char *expr,
                       cvt_field_kind kind, size_t n, uint64_t seed)
{
    cvt_density_error de;
    CHECK_OK(cvt_density_new(expr, kind, NULL, rho, &de));
    double *xy;
    CHECK_OK(cvt_lloyd_sample(dom, *rho, n, seed, NULL, &xy));
    cvt_lloyd *L = NULL;
    char why[512];
    CHECK_OK(cvt_lloyd_new(p, dom, *rho, xy, n, &L, why, sizeof why));
    free(xy);
    return L;
}

static void test_hexagonal_constant(void)
{
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_params p = cvt_params_default();
    p.iters = 500;
    mono m = {0, 0, 0};
    p.progress = track;
    p.progress_ctx = &m;
    cvt_density *rho;
    cvt_lloyd *L = make(&p, &dom, &rho, "uniform", CVT_FIELD_DENSITY, 1000, 42);
    if (!L) return;
    int done;
    CHECK_OK(cvt_lloyd_run(L, &done));
    CHECK(done == 500);
    /* monotone up to round-off: any increase must be at the 1e-12 level */
    CHECK_MSG(m.worst_increase <= 1e-12, "energy increased by %.3g relative (%d times)",
              m.worst_increase, m.increases);
    double e = m.prev * 1000.0;
    CHECK_MSG(fabs(e - TWO_G) <= 0.02 * TWO_G, "E*N/|Omega|^2 = %.6f, 2G = %.6f (%.2f%% above)", e,
              TWO_G, 100 * (e / TWO_G - 1));
    fprintf(stderr, "  L2 N=1000 500 iters: E*N/A^2 = %.6f (%.2f%% above 2G)\n", e,
            100 * (e / TWO_G - 1));
    cvt_lloyd_delete(L);
    cvt_density_delete(rho);
    cvt_domain_free(&dom);
}

/* Share of cells whose area is at least `ratio` of their bounding box's. */
static double aligned_share(const cvt_cells *c, double ratio)
{
    size_t good = 0, total = 0;
    for (size_t i = 0; i < c->n; i++) {
        size_t k0 = c->start[i], k = c->start[i + 1] - k0;
        if (k < 3) continue;
        total++;
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        for (size_t q = 0; q < k; q++) {
            x0 = fmin(x0, c->vx[k0 + q]), x1 = fmax(x1, c->vx[k0 + q]);
            y0 = fmin(y0, c->vy[k0 + q]), y1 = fmax(y1, c->vy[k0 + q]);
        }
        double a = cvt_clip_area(c->vx + k0, c->vy + k0, k);
        good += a >= ratio * (x1 - x0) * (y1 - y0);
    }
    return total ? (double)good / (double)total : 0;
}

static double share_after(cvt_norm norm, double *before)
{
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_params p = cvt_params_default();
    p.norm = norm;
    p.iters = 300;
    cvt_density *rho;
    cvt_lloyd *L = make(&p, &dom, &rho, "uniform", CVT_FIELD_DENSITY, 400, 7);
    if (!L) return 0;
    const cvt_cells *c = cvt_lloyd_cells(L);
    CHECK_OK(cvt_lloyd_finish(L));
    *before = aligned_share(c, 0.9);
    int done;
    cvt_status s = cvt_lloyd_run(L, &done);
    CHECK_MSG(s == CVT_OK, "run: %s", cvt_lloyd_error(L));
    double after = aligned_share(c, 0.9);
    cvt_lloyd_delete(L);
    cvt_density_delete(rho);
    cvt_domain_free(&dom);
    return after;
}

static void test_linf_alignment(void)
{
    double b_inf, b_2;
    double a_inf = share_after(CVT_NORM_LINF, &b_inf), a_2 = share_after(CVT_NORM_L2, &b_2);
    fprintf(stderr, "  N=400, 300 iterations: nearly axis-aligned rectangles: Linf %.1f%% "
            "(start %.1f%%), L2 %.1f%% (start %.1f%%)\n", 100 * a_inf, 100 * b_inf, 100 * a_2,
            100 * b_2);
    CHECK_MSG(a_inf >= 0.7, "Linf: only %.1f%% of the cells are nearly axis-aligned rectangles",
              100 * a_inf);
    CHECK_MSG(a_2 <= 0.1, "L2: %.1f%% of the cells are nearly axis-aligned rectangles", 100 * a_2);
}

static double spread(const double *v, size_t n)
{
    double mean = 0, var = 0;
    for (size_t i = 0; i < n; i++) mean += v[i];
    mean /= (double)n;
    for (size_t i = 0; i < n; i++) var += (v[i] - mean) * (v[i] - mean);
    return sqrt(var / (double)n) / mean;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void test_density_follows_size(void)
{
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_params p = cvt_params_default();
    p.iters = 1;
    cvt_density *rho;
    /* h grows from 0.02 at x = 0 to 0.06 at x = 1 */
    cvt_density_error de;
    CHECK_OK(cvt_density_new("0.02 + 0.04 * x", CVT_FIELD_SIZE, NULL, &rho, &de));
    cvt_lloyd *L;
    size_t n = cvt_lloyd_count_from_size(&dom, rho);
    /* closed form: int_0^1 dx / (0.02 + 0.04x)^2 = (1/0.02 - 1/0.06) / 0.04 */
    double expect = (1 / 0.02 - 1 / 0.06) / 0.04;
    CHECK_MSG(fabs((double)n - expect) <= 0.01 * expect, "count from size %zu, expected %.1f", n, expect);
    double *xy;
    CHECK_OK(cvt_lloyd_sample(&dom, rho, n, 3, NULL, &xy));
    p.iters = 1;
    char why[256];
    CHECK_OK(cvt_lloyd_new(&p, &dom, rho, xy, n, &L, why, sizeof why));
    cvt_iter_info it;
    CHECK_OK(cvt_lloyd_step(L, &it));
    double *mass = malloc(n * sizeof *mass);
    memcpy(mass, cvt_lloyd_moments(L)->mass, n * sizeof *mass);
    double s0 = spread(mass, n);
    for (int k = 0; k < 200; k++) CHECK_OK(cvt_lloyd_step(L, &it));
    memcpy(mass, cvt_lloyd_moments(L)->mass, n * sizeof *mass);
    double s1 = spread(mass, n);
    /* mass_i * h(x_i)^2 is what a CVT equalises */
    const double *g0 = cvt_lloyd_points(L, NULL);
    double *mh = malloc(n * sizeof *mh);
    for (size_t i = 0; i < n; i++) {
        double h = 0.02 + 0.04 * g0[2 * i];
        mh[i] = mass[i] * h * h;
    }
    double s2 = spread(mh, n);
    free(mh);
    fprintf(stderr, "  mass spread %.3f -> %.3f; spread of mass*h^2 %.3f\n", s0, s1, s2);
    CHECK_MSG(s1 < s0, "cell masses spread %.3f -> %.3f", s0, s1);
    CHECK_MSG(s2 < 0.15, "spread of mass * h^2: %.3f", s2);
    /* cell size / h(x_i): sqrt(area) / h, median per band of x, must agree
     * across the domain within 15% */
    const double *g = cvt_lloyd_points(L, NULL);
    const cvt_cells *c = cvt_lloyd_cells(L);
    double med[4];
    for (int b = 0; b < 4; b++) {
        double *r = malloc(n * sizeof *r);
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            double x = g[2 * i], y = g[2 * i + 1];
            if (x < 0.1 + 0.2 * b || x >= 0.3 + 0.2 * b || y < 0.1 || y > 0.9) continue;
            size_t k0 = c->start[i];
            double a = cvt_clip_area(c->vx + k0, c->vy + k0, c->start[i + 1] - k0);
            r[m++] = sqrt(a) / (0.02 + 0.04 * x);
        }
        qsort(r, m, sizeof *r, cmp_d);
        med[b] = m ? r[m / 2] : 0;
        free(r);
    }
    for (int b = 1; b < 4; b++)
        CHECK_MSG(fabs(med[b] / med[0] - 1) < 0.15, "size/h median %.3f in band %d vs %.3f", med[b], b,
                  med[0]);
    free(mass);
    free(xy);
    cvt_lloyd_delete(L);
    cvt_density_delete(rho);
    cvt_domain_free(&dom);
}

/* counting allocator (safe on the cells' threads) */
typedef struct { atomic_long calls; } counter;
static void *c_alloc(void *ctx, size_t s) { atomic_fetch_add(&((counter *)ctx)->calls, 1); return malloc(s); }
static void *c_realloc(void *ctx, void *p, size_t o, size_t s)
{
    (void)o;
    atomic_fetch_add(&((counter *)ctx)->calls, 1);
    return realloc(p, s);
}
static void c_free(void *ctx, void *p) { (void)ctx; free(p); }

static void test_no_allocation_in_loop(void)
{
    /* L2; L-inf; L-inf with its energy in every iteration; L2 and L-inf
     * with the cells on 3 threads (which take the cells' pieces in an
     * order that changes from one iteration to the next) */
    for (int job = 0; job < 5; job++) {
        int norm = job < 3 ? job : job - 3;
        cvt_domain dom;
        cvt_domain_init(&dom, NULL);
        CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
        counter cnt;
        atomic_init(&cnt.calls, 0);
        cvt_allocator a = {c_alloc, c_realloc, c_free, &cnt};
        cvt_params p = cvt_params_default();
        p.norm = norm ? CVT_NORM_LINF : CVT_NORM_L2;
        p.energy_inf = norm == 2;
        p.cell_threads = job < 3 ? 1 : 3;
        p.alloc = &a;
        cvt_density *rho;
        cvt_density_error de;
        CHECK_OK(cvt_density_new("cross", CVT_FIELD_SIZE, NULL, &rho, &de));
        double *xy;
        CHECK_OK(cvt_lloyd_sample(&dom, rho, 3000, 5, NULL, &xy));
        cvt_lloyd *L;
        char why[256];
        CHECK_OK(cvt_lloyd_new(&p, &dom, rho, xy, 3000, &L, why, sizeof why));
        cvt_iter_info it;
        CHECK_OK(cvt_lloyd_step(L, &it));
        CHECK_OK(cvt_lloyd_step(L, &it));
        long after_first = atomic_load(&cnt.calls);
        for (int k = 0; k < 20; k++) CHECK_OK(cvt_lloyd_step(L, &it));
        long more = atomic_load(&cnt.calls) - after_first;
        CHECK_MSG(more == 0, "%s%s: %ld allocations in 20 iterations",
                  norm == 2 ? "Linf with its energy" : norm ? "Linf" : "L2",
                  job >= 3 ? ", cells on 3 threads" : "", more);
        cvt_lloyd_delete(L);
        cvt_density_delete(rho);
        free(xy);
        cvt_domain_free(&dom);
    }
}

static void test_deterministic(void)
{
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    double *res[2];
    for (int r = 0; r < 2; r++) {
        cvt_params p = cvt_params_default();
        p.iters = 20;
        cvt_density *rho;
        cvt_lloyd *L = make(&p, &dom, &rho, "cross", CVT_FIELD_SIZE, 2000, 9);
        int done;
        CHECK_OK(cvt_lloyd_run(L, &done));
        res[r] = malloc(4000 * sizeof(double));
        memcpy(res[r], cvt_lloyd_points(L, NULL), 4000 * sizeof(double));
        cvt_lloyd_delete(L);
        cvt_density_delete(rho);
    }
    CHECK(memcmp(res[0], res[1], 4000 * sizeof(double)) == 0);
    free(res[0]);
    free(res[1]);
    cvt_domain_free(&dom);
}

static void test_linf_energy(void)
{
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    enum { N = 1500, K = 10 };
    cvt_density *rho[2];
    cvt_lloyd *L[2];
    for (int r = 0; r < 2; r++) {
        cvt_params p = cvt_params_default();
        p.norm = CVT_NORM_LINF;
        p.iters = K;
        p.energy_inf = r; /* run 0: off, run 1: in every iteration */
        L[r] = make(&p, &dom, &rho[r], "cross", CVT_FIELD_SIZE, N, 4);
    }
    cvt_iter_info it[2];
    for (int k = 0; k < K; k++) {
        CHECK_OK(cvt_lloyd_step(L[0], &it[0]));
        CHECK_OK(cvt_lloyd_step(L[1], &it[1]));
        CHECK(isnan(it[0].energy_inf));
        CHECK(it[1].energy_inf > 0 && it[1].energy_inf <= it[1].energy);
        CHECK(it[0].energy == it[1].energy);
    }
    CHECK(memcmp(cvt_lloyd_points(L[0], NULL), cvt_lloyd_points(L[1], NULL),
                 2 * N * sizeof(double)) == 0);
    double e2, einf;
    CHECK_OK(cvt_lloyd_energy(L[0], &e2, &einf));
    CHECK_OK(cvt_lloyd_step(L[1], &it[1]));
    CHECK_MSG(e2 == it[1].energy && einf == it[1].energy_inf,
              "energy %.17g vs %.17g, L-inf %.17g vs %.17g", e2, it[1].energy, einf,
              it[1].energy_inf);
    /* |v|_inf <= |v|_2 <= sqrt 2 |v|_inf */
    CHECK(einf < e2 && e2 < 2 * einf);
    for (int r = 0; r < 2; r++) cvt_lloyd_delete(L[r]), cvt_density_delete(rho[r]);
    cvt_domain_free(&dom);
}

static void test_bad_input(void)
{
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    CHECK_OK(cvt_domain_box(&dom, 0, 0, 1, 1));
    cvt_density *rho;
    cvt_density_error de;
    CHECK_OK(cvt_density_new("uniform", CVT_FIELD_DENSITY, NULL, &rho, &de));
    double xy[8] = {0.1, 0.1, 0.5, 0.9, 0.9, 0.2, 1.5, 0.5};
    cvt_params p = cvt_params_default();
    cvt_lloyd *L;
    char why[256];
    CHECK(cvt_lloyd_new(&p, &dom, rho, xy, 2, &L, why, sizeof why) == CVT_ERR_INPUT);
    CHECK(cvt_lloyd_new(&p, &dom, rho, xy, 4, &L, why, sizeof why) == CVT_ERR_INPUT);
    CHECK_MSG(strstr(why, "generator 4") != NULL, "why: %s", why);
    p.iters = 0;
    CHECK(cvt_lloyd_new(&p, &dom, rho, xy, 3, &L, why, sizeof why) == CVT_ERR_INPUT);
    p.iters = 1;
    p.degree = 99;
    CHECK(cvt_lloyd_new(&p, &dom, rho, xy, 3, &L, why, sizeof why) == CVT_ERR_INPUT);
    cvt_density_delete(rho);
    cvt_domain_free(&dom);
}

int main(void)
{
    RUN(test_bad_input);
    RUN(test_deterministic);
    RUN(test_linf_energy);
    RUN(test_no_allocation_in_loop);
    RUN(test_density_follows_size);
    RUN(test_hexagonal_constant);
    RUN(test_linf_alignment);
    return harness_summary("test_lloyd");
}
