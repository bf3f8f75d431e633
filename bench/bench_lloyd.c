/* bench_lloyd: time per Lloyd iteration and per phase (triangulate, cells,
 * centroids, move, as cvt_iter_info reports them) with the serial centroid
 * path, against the project's targets.
 *
 * Jobs: the unit square, N = 1e4, 1e5, 1e6 random initial generators (seed
 * 1, point density proportional to rho^(1/2), as cvt_lloyd_sample draws
 * them), density "uniform" and size field "cross", norms L2 and L-inf,
 * quadrature degree 5.  Each job makes WARM warm-up iterations (the first
 * builds the triangulation from scratch and sizes every buffer) and then
 * TIMED timed ones (fewer for L-inf at 1e6, whose iterations are long); every
 * figure is the median over the timed iterations.  The iteration is timed
 * in wall-clock and in the calling thread's CPU time around cvt_lloyd_step,
 * the phases in CPU time (cvt_iter_info's c_* fields): the whole serial
 * path runs on that thread, so a wall time well above the CPU time means
 * the machine was busy, and the CPU figures are the ones to compare.
 *
 * A second table runs the same jobs with the cells built on one thread and
 * on BENCH_THREADS (default one a processor; cvt_params.cell_threads), in
 * wall time, the iteration's and the cells' (t_cells): threads have no one
 * CPU clock.
 *
 * BENCH_QUICK=1: N = 2e3 and 1e4, fewer iterations (a smoke test).
 * BENCH_SIZES=1e4,1e5 overrides the sizes.  Prints a markdown section.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cvt_lloyd.h"
#include "cvt_pool.h"

enum { MAX_TIMED = 16, MAX_SIZES = 8 };

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(const double *v, int n)
{
    double s[MAX_TIMED];
    memcpy(s, v, (size_t)n * sizeof *s);
    qsort(s, (size_t)n, sizeof *s, cmp_d);
    return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The 1-minute load average, or -1 where /proc is not there. */
static double load_avg(void)
{
    FILE *f = fopen("/proc/loadavg", "r");
    double l = -1;
    if (f) {
        if (fscanf(f, "%lf", &l) != 1) l = -1;
        fclose(f);
    }
    return l;
}

/* "1e5" for powers of ten, else the digits. */
static const char *size_str(size_t n, char *buf, size_t cap)
{
    int e = 0;
    size_t m = n;
    while (m >= 10 && m % 10 == 0) m /= 10, e++;
    if (m == 1 && e > 0) snprintf(buf, cap, "1e%d", e);
    else snprintf(buf, cap, "%zu", n);
    return buf;
}

static int quick_mode(void)
{
    const char *q = getenv("BENCH_QUICK");
    return q && *q && strcmp(q, "0") != 0;
}

/* Comma-separated sizes ("1e4,1e5"); returns how many were read. */
static int parse_sizes(const char *s, size_t *out, int cap)
{
    int k = 0;
    while (s && *s && k < cap) {
        char *end;
        double v = strtod(s, &end);
        if (end == s) break;
        if (v >= 3 && v <= 1e8) out[k++] = (size_t)(v + 0.5);
        s = *end == ',' ? end + 1 : end;
        if (*end != ',') break;
    }
    return k;
}

typedef struct job_fig {
    int timed;
    double iter, cpu, tri, cells, cent, move; /* medians, seconds */
    double wcells;                            /* the cells' wall time, median */
} job_fig;

/* Runs one job; 0 on success, else prints why to stderr and returns 1. */
static int run_job(const cvt_domain *dom, const cvt_density *rho,
                   const double *xy, size_t n, cvt_norm norm, int warm,
                   int timed, int cell_threads, job_fig *f)
{
    cvt_params p = cvt_params_default();
    p.norm = norm;
    p.cell_threads = cell_threads;
    p.iters = warm + timed;
    p.centroids = CVT_CENTROIDS_SERIAL;
    cvt_lloyd *L = NULL;
    char why[1024];
    if (cvt_lloyd_new(&p, dom, rho, xy, n, &L, why, sizeof why) != CVT_OK) {
        fprintf(stderr, "bench_lloyd: %s\n", why);
        return 1;
    }
    double it[MAX_TIMED], cpu[MAX_TIMED], tri[MAX_TIMED], cel[MAX_TIMED],
        cen[MAX_TIMED], mov[MAX_TIMED], wcel[MAX_TIMED];
    for (int k = 0; k < warm + timed; k++) {
        cvt_iter_info info;
        double w0 = cvt_now(), c0 = thread_cpu();
        cvt_status s = cvt_lloyd_step(L, &info);
        double c1 = thread_cpu(), w1 = cvt_now();
        if (s != CVT_OK) {
            fprintf(stderr, "bench_lloyd: iteration %d: %s\n", k + 1,
                    cvt_lloyd_error(L));
            cvt_lloyd_delete(L);
            return 1;
        }
        int j = k - warm;
        if (j < 0) continue;
        it[j] = w1 - w0;
        cpu[j] = c1 - c0;
        tri[j] = info.c_triangulate;
        cel[j] = info.c_cells;
        wcel[j] = info.t_cells;
        cen[j] = info.c_centroids;
        mov[j] = info.c_move;
    }
    cvt_lloyd_delete(L);
    f->timed = timed;
    f->iter = median(it, timed);
    f->cpu = median(cpu, timed);
    f->tri = median(tri, timed);
    f->cells = median(cel, timed);
    f->cent = median(cen, timed);
    f->move = median(mov, timed);
    f->wcells = median(wcel, timed);
    return 0;
}

int main(void)
{
    int quick = quick_mode();
    size_t sizes[MAX_SIZES] = {10000, 100000, 1000000};
    int n_sizes = 3;
    if (quick) {
        sizes[0] = 2000, sizes[1] = 10000;
        n_sizes = 2;
    }
    int given = parse_sizes(getenv("BENCH_SIZES"), sizes, MAX_SIZES);
    if (given > 0) n_sizes = given;
    const int warm = quick ? 1 : 2;

    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    if (cvt_domain_box(&dom, 0, 0, 1, 1) != CVT_OK) return 1;
    static const struct {
        const char *text;
        cvt_field_kind kind;
    } fields[2] = {{"uniform", CVT_FIELD_DENSITY}, {"cross", CVT_FIELD_SIZE}};

    printf("## Lloyd iteration, serial path (bench_lloyd)\n\n");
    printf("Unit square, random initial generators (seed 1, point density "
           "proportional to rho^(1/2)), serial centroids, quadrature degree "
           "%d. Per job %d warm-up iteration%s, then the median of the timed "
           "ones (count in the table). *iteration* is wall-clock "
           "milliseconds, *CPU* the calling thread's CPU time per "
           "iteration, and the phases are CPU milliseconds of that thread "
           "from cvt_iter_info: everything here runs on that thread, so "
           "wall well above CPU means the machine was shared. Load average (1 min) at "
           "the start: %.2f.\n\n",
           cvt_params_default().degree, warm, warm == 1 ? "" : "s", load_avg());
    printf("Targets: at N = 1e4 an iteration <= 10 ms, i.e. >= 20x faster "
           "than a scipy/qhull Lloyd iteration with clipped cells (about "
           "0.2 s at N = 1e4 on the project's machine; quoted, not measured "
           "by this program; an L2 target, qhull has no L-inf diagram); at "
           "N = 1e6, in both norms, an iteration < 1.5 s with the "
           "serial path. *Met* compares the wall median (and the CPU "
           "median, in brackets) with the target.\n\n");
    printf("| N | density | norm | timed | iteration | CPU | triangulate | "
           "cells | centroids | move | target | met |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    fflush(stdout);

    int failed = 0;
    for (int si = 0; si < n_sizes; si++) {
        size_t n = sizes[si];
        for (int fi = 0; fi < 2; fi++) {
            cvt_density *rho = NULL;
            cvt_density_error derr;
            if (cvt_density_new(fields[fi].text, fields[fi].kind, NULL, &rho,
                                &derr) != CVT_OK) {
                fprintf(stderr, "bench_lloyd: density: %s\n", derr.message);
                return 1;
            }
            double *xy = NULL;
            if (cvt_lloyd_sample(&dom, rho, n, 1, NULL, &xy) != CVT_OK) {
                fprintf(stderr, "bench_lloyd: sampling %zu points failed\n", n);
                return 1;
            }
            for (int norm = 0; norm <= 1; norm++) {
                cvt_norm nm = norm ? CVT_NORM_LINF : CVT_NORM_L2;
                int timed = quick ? 3 : (norm && n >= 500000) ? 3 : 5;
                job_fig f;
                if (run_job(&dom, rho, xy, n, nm, warm, timed, 1, &f)) {
                    failed = 1;
                    continue;
                }
                /* qhull has no L-inf diagram: the 1e4 target is an L2 one */
                double target = n == 10000 && !norm ? 0.010
                                : n == 1000000      ? 1.5
                                                    : 0;
                char tcol[32] = "-", mcol[32] = "-";
                if (target > 0) {
                    snprintf(tcol, sizeof tcol, "%s %.0f ms",
                             n == 10000 ? "<=" : "<", 1e3 * target);
                    int mw = n == 10000 ? f.iter <= target : f.iter < target;
                    int mc = n == 10000 ? f.cpu <= target : f.cpu < target;
                    snprintf(mcol, sizeof mcol, "%s (%s)", mw ? "yes" : "no",
                             mc ? "yes" : "no");
                }
                char nb[32];
                printf("| %s | %s | %s | %d | %.2f | %.2f | %.2f | %.2f | "
                       "%.2f | %.2f | %s | %s |\n",
                       size_str(n, nb, sizeof nb), fields[fi].text, norm ? "Linf" : "L2", f.timed,
                       1e3 * f.iter, 1e3 * f.cpu, 1e3 * f.tri, 1e3 * f.cells,
                       1e3 * f.cent, 1e3 * f.move, tcol, mcol);
                fflush(stdout);
            }
            cvt_free(NULL, xy);
            cvt_density_delete(rho);
        }
    }
    printf("\nLoad average (1 min) at the end: %.2f. Times in milliseconds; "
           "the phases need not add up to the iteration exactly (medians are "
           "taken separately).\n\n", load_avg());

    int k = getenv("BENCH_THREADS") ? atoi(getenv("BENCH_THREADS")) : cvt_pool_cpus();
    if (k < 2) k = 2;
    printf("### The cells on %d threads (--cell-threads %d)\n\n", k, k);
    printf("The same jobs, wall milliseconds: the iteration and its cells phase "
           "(cvt_iter_info.t_cells) with the cells on 1 thread and on %d; the "
           "generators are the same bit for bit either way.\n\n", k);
    printf("| N | density | norm | iteration, 1 thread | %d threads | cells, 1 thread "
           "| %d threads | cells speed-up |\n|---|---|---|---|---|---|---|---|\n", k, k);
    for (int si = 0; si < n_sizes; si++) {
        size_t n = sizes[si];
        for (int fi = 0; fi < 2; fi++) {
            cvt_density *rho = NULL;
            cvt_density_error derr;
            double *xy = NULL;
            if (cvt_density_new(fields[fi].text, fields[fi].kind, NULL, &rho, &derr) != CVT_OK ||
                cvt_lloyd_sample(&dom, rho, n, 1, NULL, &xy) != CVT_OK) {
                cvt_density_delete(rho);
                failed = 1;
                continue;
            }
            for (int norm = 0; norm <= 1; norm++) {
                cvt_norm nm = norm ? CVT_NORM_LINF : CVT_NORM_L2;
                int timed = quick ? 3 : (norm && n >= 500000) ? 3 : 5;
                job_fig one, many;
                if (run_job(&dom, rho, xy, n, nm, warm, timed, 1, &one) ||
                    run_job(&dom, rho, xy, n, nm, warm, timed, k, &many)) {
                    failed = 1;
                    continue;
                }
                char nb[32];
                printf("| %s | %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
                       size_str(n, nb, sizeof nb), fields[fi].text, norm ? "Linf" : "L2",
                       1e3 * one.iter, 1e3 * many.iter, 1e3 * one.wcells, 1e3 * many.wcells,
                       one.wcells / many.wcells);
                fflush(stdout);
            }
            cvt_free(NULL, xy);
            cvt_density_delete(rho);
        }
    }
    printf("\n");
    cvt_domain_free(&dom);
    return failed;
}
