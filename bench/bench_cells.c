/* bench_cells: the cost of the Voronoi cells (cvt_cells_build) against the
 * cost of the triangulation they are built from, in both norms.
 *
 * Point sets (fixed seeds), in the unit square: uniform random points, and
 * a jittered grid (every point moved by up to +-15% of the spacing), which
 * is what the cells see in a Lloyd run.  Sizes 1e5 and 1e6 (BENCH_QUICK=1:
 * 1e4 only, a smoke test).
 *
 * Figures, each the median of RUNS runs on structures reused from run to
 * run (as in a Lloyd loop), in CPU seconds of the calling thread (the code
 * is serial, and CPU time stays meaningful on a shared machine):
 *   - the L2 triangulation alone (the reference), a first build;
 *   - the L2 triangulation followed by the L2 cells;
 *   - the L-inf triangulation followed by the L-inf cells;
 * as points per second, and the ratios the targets are stated in: L-inf
 * triangulation over L2 triangulation (target <= 1.3), and for each norm the
 * cells over that norm's triangulation (target <= 0.5); then the cells'
 * own cost in microseconds per cell, which does not move when the
 * triangulation gets faster.
 * A second table builds the cells on threads (cvt_cells_set_threads: the
 * thread count BENCH_THREADS, default one a processor) against one thread,
 * in wall seconds (threads have no one CPU clock), with the triangulation
 * of the same norm timed in the same run: the medians of ROUNDS builds,
 * alternating (more of them: wall time on a shared machine moves more
 * than one thread's CPU time).  Its ratio is the one a Lloyd run with --cell-threads sees.
 * Prints a markdown section.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cvt_cells.h"

enum { RUNS = 3, ROUNDS = 7 };

#define TARGET_DT_RATIO 1.3    /* L-inf triangulation / L2 triangulation */
#define TARGET_CELLS_RATIO 0.5 /* cells / triangulation, each norm */

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

typedef enum { SET_UNIFORM, SET_JITTER } set_kind;
static const char *set_name[] = {"uniform", "jittered grid (Lloyd-like)"};

/* n points of the kind; a grid set has side^2 points (side = round(sqrt n)). */
static double *make_set(set_kind kind, size_t *n, uint64_t seed)
{
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    size_t m = *n;
    if (kind == SET_JITTER) {
        size_t side = (size_t)llround(sqrt((double)m));
        m = side * side;
        double *xy = malloc(2 * m * sizeof *xy);
        if (!xy) return NULL;
        double h = 1.0 / (double)side;
        for (size_t i = 0; i < m; i++) {
            double jx = 0.3 * (cvt_rng_uniform(&r) - 0.5), jy = 0.3 * (cvt_rng_uniform(&r) - 0.5);
            xy[2 * i] = h * ((double)(i % side) + 0.5 + jx);
            xy[2 * i + 1] = h * ((double)(i / side) + 0.5 + jy);
        }
        *n = m;
        return xy;
    }
    double *xy = malloc(2 * m * sizeof *xy);
    if (!xy) return NULL;
    for (size_t i = 0; i < 2 * m; i++) xy[i] = cvt_rng_uniform(&r);
    return xy;
}

typedef struct timing {
    double dt, cells; /* median CPU seconds */
    size_t clipped;
    int ok;
} timing;

/* RUNS builds of the triangulation and the cells in one norm. */
static timing measure(cvt_norm norm, const double *xy, size_t n, const cvt_domain *dom)
{
    timing t = {0, 0, 0, 1};
    double tdt[RUNS], tc[RUNS];
    cvt_dt dt;
    cvt_cells c;
    cvt_dt_init(&dt, norm, NULL);
    cvt_cells_init(&c, NULL);
    for (int k = 0; k < RUNS && t.ok; k++) {
        double t0 = cpu_now();
        cvt_status s = cvt_dt_build(&dt, xy, n);
        double t1 = cpu_now();
        if (s == CVT_OK) s = cvt_cells_build(&dt, dom, &c);
        double t2 = cpu_now();
        if (s != CVT_OK) {
            fprintf(stderr, "bench_cells: %s\n", cvt_status_str(s));
            t.ok = 0;
        }
        tdt[k] = t1 - t0, tc[k] = t2 - t1;
    }
    if (t.ok) t.dt = median(tdt, RUNS), t.cells = median(tc, RUNS), t.clipped = c.n_clipped;
    cvt_cells_free(&c);
    cvt_dt_free(&dt);
    return t;
}

typedef struct wall_timing {
    double dt, one, many; /* median wall seconds: triangulation, cells 1 and k threads */
    int ok;
} wall_timing;

/* ROUNDS rounds of: the triangulation, its cells on one thread, on k. */
static wall_timing measure_threads(cvt_norm norm, const double *xy, size_t n,
                                   const cvt_domain *dom, int k)
{
    wall_timing t = {0, 0, 0, 1};
    double tdt[ROUNDS], t1[ROUNDS], tk[ROUNDS];
    cvt_dt dt;
    cvt_cells one, many;
    cvt_dt_init(&dt, norm, NULL);
    cvt_cells_init(&one, NULL);
    cvt_cells_init(&many, NULL);
    if (cvt_cells_set_threads(&many, k) != CVT_OK) t.ok = 0;
    for (int r = 0; r < ROUNDS && t.ok; r++) {
        double a = cvt_now();
        cvt_status s = cvt_dt_build(&dt, xy, n);
        double b = cvt_now();
        if (s == CVT_OK) s = cvt_cells_build(&dt, dom, &one);
        double c = cvt_now();
        if (s == CVT_OK) s = cvt_cells_build(&dt, dom, &many);
        double d = cvt_now();
        if (s != CVT_OK) {
            fprintf(stderr, "bench_cells: %s\n", cvt_status_str(s));
            t.ok = 0;
        }
        tdt[r] = b - a, t1[r] = c - b, tk[r] = d - c;
    }
    if (t.ok) t.dt = median(tdt, ROUNDS), t.one = median(t1, ROUNDS), t.many = median(tk, ROUNDS);
    cvt_cells_free(&one);
    cvt_cells_free(&many);
    cvt_dt_free(&dt);
    return t;
}

static const char *verdict(double v, double target) { return v <= target ? "met" : "MISSED"; }

int main(void)
{
    int quick = getenv("BENCH_QUICK") && getenv("BENCH_QUICK")[0] == '1';
    size_t sizes[] = {100000, 1000000};
    size_t n_sizes = 2;
    if (quick) sizes[0] = 10000, n_sizes = 1;
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    if (cvt_domain_box(&dom, 0, 0, 1, 1) != CVT_OK) return 1;

    printf("## Voronoi cells against the triangulation (bench_cells)\n\n");
    printf("Median of %d runs, CPU time of one thread, structures reused between runs; "
           "points/s in millions.  dt: cvt_dt_build; cells: cvt_cells_build on it.  "
           "Targets: L-inf dt / L2 dt <= %.1f, cells / dt <= %.1f in each norm.\n\n",
           RUNS, TARGET_DT_RATIO, TARGET_CELLS_RATIO);
    printf("| points | n | L2 dt | L2 dt+cells | L-inf dt | L-inf dt+cells | L-inf dt / L2 dt "
           "| L2 cells / dt | L-inf cells / dt | L2 cells us/cell | L-inf cells us/cell |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    int missed = 0;
    for (int kind = 0; kind < 2; kind++) {
        for (size_t si = 0; si < n_sizes; si++) {
            size_t n = sizes[si];
            double *xy = make_set((set_kind)kind, &n, 1000 + si);
            if (!xy) return 1;
            timing l2 = measure(CVT_NORM_L2, xy, n, &dom);
            timing li = measure(CVT_NORM_LINF, xy, n, &dom);
            free(xy);
            if (!l2.ok || !li.ok) return 1;
            double rdt = li.dt / l2.dt, r2 = l2.cells / l2.dt, ri = li.cells / li.dt;
            printf("| %s | %zu | %.2f | %.2f | %.2f | %.2f | %.2f (%s) | %.2f (%s) | %.2f (%s) "
                   "| %.2f | %.2f |\n",
                   set_name[kind], n, 1e-6 * (double)n / l2.dt,
                   1e-6 * (double)n / (l2.dt + l2.cells), 1e-6 * (double)n / li.dt,
                   1e-6 * (double)n / (li.dt + li.cells), rdt, verdict(rdt, TARGET_DT_RATIO), r2,
                   verdict(r2, TARGET_CELLS_RATIO), ri, verdict(ri, TARGET_CELLS_RATIO),
                   1e6 * l2.cells / (double)n, 1e6 * li.cells / (double)n);
            fflush(stdout);
            missed += rdt > TARGET_DT_RATIO || r2 > TARGET_CELLS_RATIO || ri > TARGET_CELLS_RATIO;
        }
    }
    printf("\n%s\n\n", missed ? "Some targets missed (marked MISSED)." : "All targets met.");

    int k = getenv("BENCH_THREADS") ? atoi(getenv("BENCH_THREADS")) : cvt_pool_cpus();
    if (k < 2) k = 2;
    printf("### The cells on %d threads\n\n", k);
    printf("Median of %d rounds (triangulation, its cells on 1 thread, on %d), wall seconds; "
           "the cells are the same on any number of threads.  us/cell: the cells' wall time a "
           "cell; cells / dt: over the same norm's triangulation, timed in the same round "
           "(target <= %.1f).\n\n", ROUNDS, k, TARGET_CELLS_RATIO);
    printf("| points | n | norm | dt us/pt | cells us/cell, 1 thread | %d threads | speedup "
           "| cells / dt, 1 thread | %d threads |\n", k, k);
    printf("|---|---:|---|---:|---:|---:|---:|---:|---:|\n");
    for (int kind = 0; kind < 2; kind++) {
        for (size_t si = 0; si < n_sizes; si++) {
            size_t n = sizes[si];
            double *xy = make_set((set_kind)kind, &n, 1000 + si);
            if (!xy) return 1;
            for (int norm = 0; norm < 2; norm++) {
                cvt_norm nm = norm ? CVT_NORM_LINF : CVT_NORM_L2;
                wall_timing w = measure_threads(nm, xy, n, &dom, k);
                if (!w.ok) return 1;
                double r1 = w.one / w.dt, rk = w.many / w.dt;
                printf("| %s | %zu | %s | %.3f | %.3f | %.3f | %.2f | %.2f (%s) | %.2f (%s) |\n",
                       set_name[kind], n, norm ? "L-inf" : "L2", 1e6 * w.dt / (double)n,
                       1e6 * w.one / (double)n, 1e6 * w.many / (double)n, w.one / w.many, r1,
                       verdict(r1, TARGET_CELLS_RATIO), rk, verdict(rk, TARGET_CELLS_RATIO));
                fflush(stdout);
            }
            free(xy);
        }
    }
    printf("\n");
    cvt_domain_free(&dom);
    return 0;
}
