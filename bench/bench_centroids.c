/* bench_centroids: the centroid step at 1e6 cells, serial C against the
 * OpenCL kernel on 1 and 2 compute units.
 *
 * Cells: random convex polygons about generators on a jittered 1000 x 1000
 * grid of the unit square, with vertex counts drawn from the distribution
 * of a Poisson-Voronoi tessellation (3..10, mean 6), in generator order.
 * Density: the built-in "cross" size field (rho = h^-4); the quadrature
 * degree is the OpenCL backend's default.  Each figure is the median of
 * RUNS timed runs after one warm-up run (which also builds the kernel).
 * OpenCL times are split into host preparation ("upload": buffer
 * wrapping, enqueueing the maps), kernel, and result mapping ("readback").
 * The machines are shared, so the CPU times are printed too: the serial
 * path's thread CPU time, and for OpenCL the CPU time of every thread but
 * the caller's (PoCL's workers) during the call.  "vs serial, CPU" is the
 * serial CPU time over the workers' CPU time divided by the units: the
 * speed-up the call would have with its units to itself and its work
 * evenly spread.
 * A second table times the serial path alone on the cells of a Lloyd run
 * (unit square, "cross", N generators sampled by cvt_lloyd_sample with seed
 * 1, two iterations, then cvt_lloyd_finish), in L2 (about 6 vertices a
 * cell) and L-inf (about 14: the bisectors bend), per cell and per fan
 * triangle, with and without the L-inf energy.
 * BENCH_QUICK=1 uses 2e4 cells (and N = 2e4); BENCH_SERIAL=1 prints only
 * the second table.  Prints a markdown section.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cvt_integrate.h"
#include "cvt_integrate_cl.h"
#include "cvt_lloyd.h"

enum { RUNS = 7 };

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

static double cpu_clock(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void make_cells(size_t side, cvt_cells *c, double **gen)
{
    /* P(k vertices) of a Poisson-Voronoi cell, k = 3..10 */
    static const double pk[8] = {0.011, 0.107, 0.259, 0.295,
                                 0.199, 0.090, 0.030, 0.009};
    size_t n = side * side;
    cvt_rng r;
    cvt_rng_seed(&r, 2024);
    memset(c, 0, sizeof *c);
    c->n = n;
    c->start = malloc((n + 1) * sizeof(cvt_idx));
    c->vx = malloc(n * 10 * sizeof(double));
    c->vy = malloc(n * 10 * sizeof(double));
    c->cap_v = n * 10;
    c->cap_n = n + 1;
    *gen = malloc(2 * n * sizeof(double));
    double hstep = 1.0 / (double)side;
    size_t nv = 0;
    for (size_t i = 0; i < n; i++) {
        double gx = ((double)(i % side) + 0.25 + 0.5 * cvt_rng_uniform(&r)) * hstep;
        double gy = ((double)(i / side) + 0.25 + 0.5 * cvt_rng_uniform(&r)) * hstep;
        (*gen)[2 * i] = gx;
        (*gen)[2 * i + 1] = gy;
        double u = cvt_rng_uniform(&r), acc = 0;
        int k = 10;
        for (int j = 0; j < 8; j++) {
            acc += pk[j];
            if (u < acc) { k = 3 + j; break; }
        }
        double ang[10], a = 0;
        for (int j = 0; j < k; j++) {
            ang[j] = a;
            a += 0.5 + cvt_rng_uniform(&r);
        }
        c->start[i] = (cvt_idx)nv;
        double rad = 0.6 * hstep;
        for (int j = 0; j < k; j++) {
            double t = ang[j] * 6.283185307179586 / a;
            c->vx[nv] = gx + rad * cos(t);
            c->vy[nv] = gy + rad * sin(t);
            nv++;
        }
    }
    c->start[n] = (cvt_idx)nv;
}

typedef struct fig { double total, upload, kernel, readback, workers; } fig;

static int run_cl(const cvt_density *rho, int units, int order, int linf,
                  const cvt_cells *c, const double *gen, cvt_moments *m,
                  fig *f, char *name, size_t name_len)
{
    cvt_cl_options o = cvt_cl_options_default();
    o.rho = rho;
    o.n_units = units;
    o.order_by_count = order;
    cvt_cl_ctx *ctx = NULL;
    char why[4096];
    if (cvt_cl_new(&o, &ctx, why, sizeof why) != CVT_OK) {
        fprintf(stderr, "bench_centroids: OpenCL: %s\n", why);
        return 0;
    }
    snprintf(name, name_len, "%s", cvt_cl_device_name(ctx));
    double t[RUNS], up[RUNS], k[RUNS], rb[RUNS], wk[RUNS];
    for (int i = -1; i < RUNS; i++) {
        double p0 = cpu_clock(CLOCK_PROCESS_CPUTIME_ID);
        double h0 = cpu_clock(CLOCK_THREAD_CPUTIME_ID);
        double t0 = cvt_now();
        cvt_status s = cvt_cl_integrate(ctx, c, gen, 0, linf, m);
        double t1 = cvt_now();
        double h1 = cpu_clock(CLOCK_THREAD_CPUTIME_ID);
        double p1 = cpu_clock(CLOCK_PROCESS_CPUTIME_ID);
        if (s != CVT_OK) {
            fprintf(stderr, "bench_centroids: %s\n", cvt_cl_error(ctx));
            cvt_cl_delete(ctx);
            return 0;
        }
        if (i < 0) continue;
        cvt_cl_timing tm = cvt_cl_last_timing(ctx);
        t[i] = t1 - t0;
        up[i] = tm.upload;
        k[i] = tm.kernel;
        rb[i] = tm.readback;
        wk[i] = (p1 - p0) - (h1 - h0);
    }
    f->total = median(t, RUNS);
    f->upload = median(up, RUNS);
    f->kernel = median(k, RUNS);
    f->readback = median(rb, RUNS);
    f->workers = median(wk, RUNS);
    cvt_cl_delete(ctx);
    return 1;
}

static double max_rel_diff(const cvt_moments *a, const cvt_moments *b,
                           size_t n)
{
    double worst = 0;
    for (size_t i = 0; i < n; i++) {
        double d = fabs(a->mass[i] - b->mass[i]) / fabs(a->mass[i]);
        double dx = fabs(a->mx[i] / a->mass[i] - b->mx[i] / b->mass[i]) /
                    fabs(a->mx[i] / a->mass[i]);
        worst = fmax(worst, fmax(d, dx));
    }
    return worst;
}

static int env_flag(const char *name)
{
    const char *v = getenv(name);
    return v && *v && strcmp(v, "0") != 0;
}

/* Serial timings on Lloyd cells of both norms; 0 on success. */
static int lloyd_cells_table(const cvt_density *rho, int degree, size_t n)
{
    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    if (cvt_domain_box(&dom, 0, 0, 1, 1) != CVT_OK) return 1;
    double *xy = NULL;
    if (cvt_lloyd_sample(&dom, rho, n, 1, NULL, &xy) != CVT_OK) {
        fprintf(stderr, "bench_centroids: sampling failed\n");
        return 1;
    }
    printf("Serial path on the cells of a Lloyd run: unit square, \"cross\", "
           "N = %zu sampled generators (seed 1), 2 iterations and the final "
           "cells, degree %d; median of %d runs after a warm-up, the calling "
           "thread's CPU time.\n\n", n, degree, RUNS);
    printf("| norm | vertices a cell | einf | total s | CPU s | ns a cell "
           "(CPU) | ns a fan triangle (CPU) |\n");
    printf("|---|---:|---|---:|---:|---:|---:|\n");
    int failed = 0;
    for (int norm = 0; norm <= 1 && !failed; norm++) {
        cvt_params p = cvt_params_default();
        p.norm = norm ? CVT_NORM_LINF : CVT_NORM_L2;
        p.iters = 2;
        p.centroids = CVT_CENTROIDS_SERIAL;
        p.degree = degree;
        cvt_lloyd *L = NULL;
        char why[1024];
        cvt_iter_info info;
        if (cvt_lloyd_new(&p, &dom, rho, xy, n, &L, why, sizeof why) != CVT_OK ||
            cvt_lloyd_step(L, &info) != CVT_OK ||
            cvt_lloyd_step(L, &info) != CVT_OK ||
            cvt_lloyd_finish(L) != CVT_OK) {
            fprintf(stderr, "bench_centroids: Lloyd run failed\n");
            cvt_lloyd_delete(L);
            failed = 1;
            break;
        }
        const cvt_cells *c = cvt_lloyd_cells(L);
        const double *gen = cvt_lloyd_points(L, NULL);
        const double nv = (double)c->start[c->n];
        for (int linf = 0; linf <= norm; linf++) {
            cvt_moments m;
            cvt_moments_init(&m, NULL);
            double ts[RUNS], tc[RUNS];
            for (int i = -1; i < RUNS; i++) {
                double c0 = cpu_clock(CLOCK_THREAD_CPUTIME_ID);
                double t0 = cvt_now();
                if (cvt_integrate_serial(c, gen, rho, degree, linf, &m) != CVT_OK) {
                    fprintf(stderr, "bench_centroids: serial path failed\n");
                    failed = 1;
                    break;
                }
                if (i >= 0) {
                    ts[i] = cvt_now() - t0;
                    tc[i] = cpu_clock(CLOCK_THREAD_CPUTIME_ID) - c0;
                }
            }
            cvt_moments_free(&m);
            if (failed) break;
            double tw = median(ts, RUNS), tcpu = median(tc, RUNS);
            printf("| %s | %.2f | %s | %.4f | %.4f | %.0f | %.1f |\n",
                   norm ? "L-inf" : "L2", nv / (double)c->n,
                   linf ? "yes" : "no", tw, tcpu, 1e9 * tcpu / (double)c->n,
                   1e9 * tcpu / nv);
            fflush(stdout);
        }
        cvt_lloyd_delete(L);
    }
    printf("\n");
    cvt_free(NULL, xy);
    cvt_domain_free(&dom);
    return failed;
}

int main(void)
{
    const int quick = env_flag("BENCH_QUICK");
    size_t side = quick ? 141 : 1000;
    cvt_cells c;
    double *gen;
    make_cells(side, &c, &gen);
    cvt_density *rho = NULL;
    cvt_density_error derr;
    if (cvt_density_new("cross", CVT_FIELD_SIZE, NULL, &rho, &derr) != CVT_OK) {
        fprintf(stderr, "bench_centroids: density: %s\n", derr.message);
        return 1;
    }
    int degree = cvt_cl_options_default().degree;
    size_t np = 0;
    const double *bary, *w;
    cvt_quadrature_rule(degree, &np, &bary, &w);

    printf("## Centroids: serial C vs OpenCL (bench_centroids)\n\n");
    if (env_flag("BENCH_SERIAL")) {
        int failed = lloyd_cells_table(rho, degree, side * side);
        cvt_density_delete(rho);
        free(c.start);
        free(c.vx);
        free(c.vy);
        free(gen);
        return failed;
    }
    printf("%zu cells, %.2f vertices a cell on average, density \"cross\", "
           "degree %d (%zu points), median of %d runs after a warm-up; "
           "seconds.\n\n", c.n, (double)c.start[c.n] / (double)c.n, degree,
           np, RUNS);

    for (int linf = 0; linf <= 1; linf++) {
        cvt_moments ms, mc;
        cvt_moments_init(&ms, NULL);
        cvt_moments_init(&mc, NULL);
        double ts[RUNS], tc[RUNS];
        for (int i = -1; i < RUNS; i++) {
            double c0 = cpu_clock(CLOCK_THREAD_CPUTIME_ID);
            double t0 = cvt_now();
            if (cvt_integrate_serial(&c, gen, rho, degree, linf, &ms) != CVT_OK) {
                fprintf(stderr, "bench_centroids: serial path failed\n");
                return 1;
            }
            if (i >= 0) {
                ts[i] = cvt_now() - t0;
                tc[i] = cpu_clock(CLOCK_THREAD_CPUTIME_ID) - c0;
            }
        }
        double tser = median(ts, RUNS), cser = median(tc, RUNS);
        printf("%s\n\n", linf ? "With the L-inf energy (einf):" :
                                "Mass, moments and L2 energy:");
        printf("| path | units | block order | total | upload | kernel | "
               "readback | CPU | speed-up vs serial | vs serial, CPU | "
               "max rel. diff |\n");
        printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
        printf("| serial C | 1 | - | %.4f | - | - | - | %.4f | 1.0 | 1.0 | - |\n",
               tser, cser);
        char name[320] = "";
        double t1 = 0;
        for (int order = 1; order >= 0; order--)
            for (int units = 1; units <= 2; units++) {
                fig f;
                if (!run_cl(rho, units, order, linf, &c, gen, &mc, &f, name,
                            sizeof name))
                    continue;
                if (order && units == 1) t1 = f.total;
                printf("| OpenCL | %d | %s | %.4f | %.4f | %.4f | %.4f | "
                       "%.4f | %.1f | %.1f | %.1e |\n", units,
                       order ? "by vertex count" : "cell order", f.total,
                       f.upload, f.kernel, f.readback, f.workers,
                       tser / f.total, cser / (f.workers / units),
                       max_rel_diff(&ms, &mc, c.n));
                if (order && units == 2 && t1 > 0)
                    printf("| | | 1 -> 2 units: | %.2fx | | | | | | | |\n",
                           t1 / f.total);
            }
        printf("\nOpenCL device: %s.\n\n", name);
        cvt_moments_free(&ms);
        cvt_moments_free(&mc);
    }
    int failed = lloyd_cells_table(rho, degree, side * side);
    cvt_density_delete(rho);
    free(c.start);
    free(c.vx);
    free(c.vy);
    free(gen);
    return failed;
}
