/* bench_scaling: strong scaling of a Lloyd run, per phase.
 *
 * The same job with the serial centroid path and with the OpenCL path on
 * 1, 2, ... up to all compute units of the device (cvt_params.threads; a new
 * context, hence a new sub-device, for every run).  Jobs, on the unit square
 * from one fixed set of random initial generators each (seed 1):
 *   cross  L2 and L-inf   size field "cross", quadrature degree 5
 *   heavy  L2             a size field with five sin/exp terms, degree 10,
 *                         so that the centroid phase dominates
 * at N = 1e5 and 1e6, ITERS = 20 iterations a run, REPS = 3 runs a
 * configuration (one for L-inf and heavy at 1e6, whose iterations take
 * seconds; the full default run takes about 25 minutes on 2 cores).  The first iteration of each run is a warm-up (first
 * triangulation, buffer sizing, the kernel's first launch) and is left out;
 * every figure is the median over the other iterations of all runs.
 *
 * The centroid phase runs on the device, and with u compute units the
 * cells are built on u threads too (cvt_params.cell_threads: the L-inf
 * cells share their work out, the L2 cells as far as cvt_cells does);
 * triangulate and move are serial C, so they bound the whole iteration
 * (Amdahl): with their time r and the rest c, no number of compute units
 * makes an iteration faster than (r + c) / r.  The serial path builds the
 * cells on one thread.  The report gives that bound, the speed-up and
 * parallel efficiency of every phase over one compute unit, and the speed-up
 * over the serial path.  Process CPU time per iteration (all threads,
 * PoCL's workers included) over wall time shows the parallelism reached.
 * A short table per job splits the OpenCL centroid time into host
 * preparation, kernel and readback (cvt_cl_last_timing) on the same cells.
 *
 * Output: a markdown section on stdout; scaling.csv (one row per job,
 * configuration and phase), speedup.svg (speed-up against compute units,
 * per phase, with the ideal line) and phases.svg (stacked phase times per
 * configuration) in the output directory: BENCH_OUT, else the first
 * argument, else "scaling" next to the program.
 * Environment: BENCH_QUICK=1 (N = 5e3, 4 iterations, 2 runs: a smoke test),
 * BENCH_SIZES=1e5,1e6, BENCH_ITERS, BENCH_REPS, BENCH_UNITS=1,2,4.
 * Without an OpenCL device the OpenCL configurations are skipped, with a
 * line saying so.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cvt_integrate_cl.h"
#include "cvt_lloyd.h"

enum {
    MAX_SIZES = 8,
    MAX_UNITS = 64,              /* configurations on the OpenCL path */
    MAX_CFG = MAX_UNITS + 1,     /* plus the serial path */
    MAX_JOBS = 3 * MAX_SIZES,
    N_PH = 6                     /* phases below */
};
enum { PH_TRI, PH_CELLS, PH_CENT, PH_MOVE, PH_ITER, PH_CPU };
static const char *const ph_name[N_PH] = {"triangulate", "cells", "centroids",
                                          "move", "iteration", "cpu_iteration"};
static const char *const ph_colour[5] = {"#1f77b4", "#ff7f0e", "#2ca02c",
                                         "#9467bd", "#111111"};

/* Five sin/exp terms; h stays in [0.012, 0.111] on the unit square. */
#define HEAVY_SIZE                                                             \
    "0.006 + 0.03*(2 + sin(9*x)*sin(7*y) + 0.5*sin(13*(x + y)))"               \
    "*(1 - 0.6*exp(-30*((x - 0.3)^2 + (y - 0.7)^2))"                           \
    " - 0.6*exp(-20*((x - 0.7)^2 + (y - 0.3)^2)))"

typedef struct samples {
    double *v;
    int n, cap;
} samples;

typedef struct cfg {
    int units;          /* 0: serial centroids */
    int ok;
    double med[N_PH], min[N_PH];
    int n_samples;
    char backend[256];
} cfg;

typedef struct job {
    const char *name, *expr;
    cvt_norm norm;
    size_t n;
    int degree, reps;
    int vectorised;     /* the kernel's density over vectors: 1, 0, -1 unknown */
    int n_cfg;
    cfg c[MAX_CFG];
} job;

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void stats(samples *s, double *med, double *mn)
{
    if (s->n == 0) {
        *med = *mn = NAN;
        return;
    }
    qsort(s->v, (size_t)s->n, sizeof *s->v, cmp_d);
    int n = s->n;
    *med = n % 2 ? s->v[n / 2] : 0.5 * (s->v[n / 2 - 1] + s->v[n / 2]);
    *mn = s->v[0];
}

static double proc_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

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

static int env_int(const char *name, int def, int lo, int hi)
{
    const char *s = getenv(name);
    if (!s || !*s) return def;
    long v = strtol(s, NULL, 10);
    return v < lo ? lo : v > hi ? hi : (int)v;
}

/* Comma-separated positive numbers ("1e5,1e6" or "1,2,4"). */
static int parse_list(const char *s, double *out, int cap)
{
    int k = 0;
    while (s && *s && k < cap) {
        char *end;
        double v = strtod(s, &end);
        if (end == s) break;
        if (v >= 1) out[k++] = v;
        if (*end != ',') break;
        s = end + 1;
    }
    return k;
}

static const char *size_str(size_t n, char *buf, size_t cap)
{
    int e = 0;
    size_t m = n;
    while (m >= 10 && m % 10 == 0) m /= 10, e++;
    if (m == 1 && e > 0) snprintf(buf, cap, "1e%d", e);
    else snprintf(buf, cap, "%zu", n);
    return buf;
}

static const char *norm_str(cvt_norm n) { return n == CVT_NORM_LINF ? "Linf" : "L2"; }

/* mkdir -p */
static int make_dirs(const char *path)
{
    char buf[4096];
    size_t len = strlen(path);
    if (len == 0 || len >= sizeof buf) return -1;
    memcpy(buf, path, len + 1);
    for (size_t i = 1; i <= len; i++) {
        if (buf[i] != '/' && buf[i] != 0) continue;
        char c = buf[i];
        buf[i] = 0;
        if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
        buf[i] = c;
    }
    return 0;
}

/* ---- running ---- */

/* PoCL 3.1's pthread workers may still be releasing the last event of a
 * context after clReleaseContext returned; a context built at once then
 * crashes there (use after free in POclReleaseEvent, seen in most quick runs
 * on a 2-core machine).  A pause after each delete, outside the timed
 * region, avoids it. */
static void cl_pause(void)
{
    struct timespec ts = {0, 100000000};
    nanosleep(&ts, NULL);
}

/* One configuration: reps runs of iters iterations; the samples of
 * iterations 2.. of every run go into s[phase]. */
static int run_cfg(const job *j, const cvt_domain *dom, const cvt_density *rho,
                   const double *xy, int iters, cfg *c, samples *s)
{
    for (int p = 0; p < N_PH; p++) s[p].n = 0;
    for (int r = 0; r < j->reps; r++) {
        cvt_params p = cvt_params_default();
        p.norm = j->norm;
        p.iters = iters;
        p.degree = j->degree;
        p.centroids = c->units ? CVT_CENTROIDS_OPENCL : CVT_CENTROIDS_SERIAL;
        p.threads = c->units;
        p.cell_threads = c->units ? c->units : 1;
        cvt_lloyd *L = NULL;
        char why[4096];
        if (cvt_lloyd_new(&p, dom, rho, xy, j->n, &L, why, sizeof why) != CVT_OK) {
            fprintf(stderr, "bench_scaling: %s, %d units: %s\n", j->name, c->units, why);
            return 0;
        }
        snprintf(c->backend, sizeof c->backend, "%s", cvt_lloyd_backend(L));
        for (int k = 0; k < iters; k++) {
            cvt_iter_info in;
            double w0 = cvt_now(), c0 = proc_cpu();
            cvt_status st = cvt_lloyd_step(L, &in);
            double c1 = proc_cpu(), w1 = cvt_now();
            if (st != CVT_OK) {
                fprintf(stderr, "bench_scaling: %s, iteration %d: %s\n", j->name, k + 1,
                        cvt_lloyd_error(L));
                cvt_lloyd_delete(L);
                return 0;
            }
            if (k == 0) continue; /* warm-up */
            double v[N_PH] = {in.t_triangulate, in.t_cells, in.t_centroids,
                              in.t_move, w1 - w0, c1 - c0};
            for (int q = 0; q < N_PH; q++) s[q].v[s[q].n++] = v[q];
        }
        cvt_lloyd_delete(L);
        if (c->units) cl_pause();
    }
    for (int q = 0; q < N_PH; q++) stats(&s[q], &c->med[q], &c->min[q]);
    c->n_samples = s[0].n;
    c->ok = 1;
    return 1;
}

/* Where the OpenCL centroid time goes: the cells of the generators after
 * one Lloyd step (a state like those timed), integrated alone by the serial
 * path and by the OpenCL context on 1 and on all units, with the context's
 * own split into host preparation, kernel and readback.  Medians of 3
 * calls (after one warm-up call for OpenCL); prints a markdown table. */
static void centroid_breakdown(const job *j, const cvt_domain *dom, const cvt_density *rho,
                               const double *xy, const int *units, int n_units)
{
    cvt_params p = cvt_params_default();
    p.norm = j->norm;
    p.iters = 1;
    p.degree = j->degree;
    cvt_lloyd *L = NULL;
    char why[4096];
    cvt_iter_info in;
    if (cvt_lloyd_new(&p, dom, rho, xy, j->n, &L, why, sizeof why) != CVT_OK) return;
    if (cvt_lloyd_step(L, &in) != CVT_OK || cvt_lloyd_finish(L) != CVT_OK) {
        cvt_lloyd_delete(L);
        return;
    }
    const cvt_cells *cells = cvt_lloyd_cells(L);
    const double *gen = cvt_lloyd_points(L, NULL);
    int linf = j->norm == CVT_NORM_LINF;
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    double t[3], tc[3];
    samples sm = {t, 0, 3}, smc = {tc, 0, 3};
    for (int k = 0; k < 3; k++) {
        double t0 = cvt_now(), c0 = thread_cpu();
        if (cvt_integrate_serial(cells, gen, rho, j->degree, linf, &m) != CVT_OK) break;
        tc[smc.n++] = thread_cpu() - c0;
        t[sm.n++] = cvt_now() - t0;
    }
    double ser, mn, serc;
    stats(&sm, &ser, &mn);
    stats(&smc, &serc, &mn);
    printf("Centroid phase alone on the cells after one step (%.2f vertices a cell), "
           "median of 3 calls, seconds.  *CPU*: the serial path's thread CPU time, "
           "for OpenCL the CPU time of PoCL's workers (every thread but the "
           "caller's); *vs serial, CPU* is the serial CPU time over the workers' "
           "CPU time per unit, the speed-up with the units to themselves:\n\n"
           "| path | units | total | host prep. | kernel | readback | CPU | vs serial C "
           "| vs serial, CPU |\n|---|---|---|---|---|---|---|---|---|\n"
           "| serial C | 1 | %.4f | - | - | - | %.4f | 1.00x | 1.00x |\n",
           (double)cells->start[cells->n] / (double)cells->n, ser, serc);
    int pick[2] = {units[0], units[n_units - 1]};
    for (int k = 0; k < (n_units > 1 ? 2 : 1); k++) {
        cvt_cl_options o = cvt_cl_options_default();
        o.rho = rho;
        o.degree = j->degree;
        o.n_units = pick[k];
        cvt_cl_ctx *ctx = NULL;
        if (cvt_cl_new(&o, &ctx, why, sizeof why) != CVT_OK) continue;
        double tt[3], up[3], ke[3], rb[3], wk[3];
        int ok = 1;
        for (int r = -1; r < 3 && ok; r++) {
            double p0 = proc_cpu(), h0 = thread_cpu(), t0 = cvt_now();
            ok = cvt_cl_integrate(ctx, cells, gen, j->degree, linf, &m) == CVT_OK;
            double t1 = cvt_now(), h1 = thread_cpu(), p1 = proc_cpu();
            if (r < 0 || !ok) continue;
            cvt_cl_timing tm = cvt_cl_last_timing(ctx);
            tt[r] = t1 - t0, up[r] = tm.upload, ke[r] = tm.kernel, rb[r] = tm.readback;
            wk[r] = (p1 - p0) - (h1 - h0);
        }
        cvt_cl_delete(ctx);
        cl_pause();
        if (!ok) continue;
        double v[5], d;
        samples a[5] = {{tt, 3, 3}, {up, 3, 3}, {ke, 3, 3}, {rb, 3, 3}, {wk, 3, 3}};
        for (int q = 0; q < 5; q++) stats(&a[q], &v[q], &d);
        printf("| OpenCL | %d | %.4f | %.4f | %.4f | %.4f | %.4f | %.2fx | %.2fx |\n",
               pick[k], v[0], v[1], v[2], v[3], v[4], ser / v[0],
               v[4] > 0 ? serc / (v[4] / pick[k]) : 0.0);
    }
    printf("\n");
    cvt_moments_free(&m);
    cvt_lloyd_delete(L);
}

/* ---- analysis ---- */

static const cfg *find_units(const job *j, int units)
{
    for (int k = 0; k < j->n_cfg; k++)
        if (j->c[k].units == units && j->c[k].ok) return &j->c[k];
    return NULL;
}

static double rest_time(const cfg *c)
{
    return c->med[PH_TRI] + c->med[PH_CELLS] + c->med[PH_MOVE];
}

/* The phases no configuration shares out: triangulate and move. */
static double serial_time(const cfg *c) { return c->med[PH_TRI] + c->med[PH_MOVE]; }

/* Sum of the four phase medians: the iteration as the phases see it. */
static double phase_sum(const cfg *c) { return rest_time(c) + c->med[PH_CENT]; }

/* ---- SVG ---- */

static double nice_step(double range, int ticks)
{
    if (!(range > 0)) return 1;
    double raw = range / ticks, p = pow(10, floor(log10(raw)));
    double m = raw / p;
    return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * p;
}

typedef struct panel {
    double x, y, w, h;          /* plot area in pixels */
    double x0, x1, y0, y1;      /* data range */
} panel;

static double px(const panel *p, double x) { return p->x + (x - p->x0) / (p->x1 - p->x0) * p->w; }
static double py(const panel *p, double y) { return p->y + p->h - (y - p->y0) / (p->y1 - p->y0) * p->h; }

static void svg_axes(FILE *f, const panel *p, const char *title, const char *ylabel,
                     int x_ticks_integer)
{
    fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='none' "
               "stroke='#888'/>\n", p->x, p->y, p->w, p->h);
    fprintf(f, "<text x='%.1f' y='%.1f' text-anchor='middle' font-size='13'>%s</text>\n",
            p->x + p->w / 2, p->y - 8, title);
    double st = nice_step(p->y1 - p->y0, 5);
    for (double v = ceil(p->y0 / st) * st; v <= p->y1 + 1e-9 * st; v += st) {
        fprintf(f, "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='#ddd'/>\n",
                p->x, py(p, v), p->x + p->w, py(p, v));
        fprintf(f, "<text x='%.1f' y='%.1f' text-anchor='end' font-size='10'>%g</text>\n",
                p->x - 4, py(p, v) + 3, v);
    }
    if (x_ticks_integer) {
        double sx = nice_step(p->x1 - p->x0, 8);
        if (sx < 1) sx = 1;
        for (double v = 1; v <= p->x1 + 1e-9; v += sx)
            fprintf(f, "<text x='%.1f' y='%.1f' text-anchor='middle' font-size='10'>%g</text>\n",
                    px(p, v), p->y + p->h + 14, v);
    }
    fprintf(f, "<text x='%.1f' y='%.1f' font-size='10' transform='rotate(-90 %.1f %.1f)' "
               "text-anchor='middle'>%s</text>\n", p->x - 34, p->y + p->h / 2,
            p->x - 34, p->y + p->h / 2, ylabel);
}

static void job_title(const job *j, char *buf, size_t cap)
{
    char nb[32];
    snprintf(buf, cap, "%s %s, N = %s, degree %d", j->name, norm_str(j->norm),
             size_str(j->n, nb, sizeof nb), j->degree);
}

enum { PW = 300, PH = 220, MARGIN_L = 60, MARGIN_T = 50, GAP_X = 80, GAP_Y = 80 };

static FILE *svg_open(const char *dir, const char *name, int cols, int rows, double *W,
                      double *H, const char *title)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "bench_scaling: %s: %s\n", path, strerror(errno));
        return NULL;
    }
    *W = MARGIN_L + cols * (PW + GAP_X);
    *H = MARGIN_T + rows * (PH + GAP_Y) + 40;
    fprintf(f, "<?xml version='1.0' encoding='UTF-8'?>\n"
               "<svg xmlns='http://www.w3.org/2000/svg' width='%.0f' height='%.0f' "
               "font-family='sans-serif'>\n<rect width='100%%' height='100%%' fill='white'/>\n"
               "<text x='%d' y='22' font-size='15'>%s</text>\n", *W, *H, MARGIN_L, title);
    return f;
}

static void legend(FILE *f, double x, double y, int n, const char *const *names,
                   const char *const *colours, int dashed_last)
{
    for (int k = 0; k < n; k++) {
        double xx = x + 120 * k;
        fprintf(f, "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' "
                   "stroke-width='3'%s/>\n<text x='%.1f' y='%.1f' font-size='11'>%s</text>\n",
                xx, y, xx + 20, y, colours[k],
                dashed_last && k == n - 1 ? " stroke-dasharray='5,4'" : "", xx + 25, y + 4,
                names[k]);
    }
}

static void svg_speedup(const char *dir, const job *jobs, int n_jobs, int cols,
                        int max_units)
{
    int rows = (n_jobs + cols - 1) / cols;
    double W, H;
    FILE *f = svg_open(dir, "speedup.svg", cols, rows, &W, &H,
                       "OpenCL path: speed-up over 1 compute unit, per phase (dashed: ideal)");
    if (!f) return;
    for (int ji = 0; ji < n_jobs; ji++) {
        const job *j = &jobs[ji];
        const cfg *one = find_units(j, 1);
        double ymax = max_units;
        for (int k = 0; one && k < j->n_cfg; k++)
            for (int q = 0; q <= PH_ITER; q++)
                if (j->c[k].ok && j->c[k].units > 0 && one->med[q] / j->c[k].med[q] > ymax)
                    ymax = one->med[q] / j->c[k].med[q];
        panel p = {MARGIN_L + (ji % cols) * (PW + GAP_X), MARGIN_T + (ji / cols) * (PH + GAP_Y),
                   PW, PH, 1, max_units > 1 ? max_units : 2, 0, ymax * 1.1};
        char t[128];
        job_title(j, t, sizeof t);
        svg_axes(f, &p, t, "speed-up", 1);
        fprintf(f, "<text x='%.1f' y='%.1f' text-anchor='middle' font-size='10'>compute "
                   "units</text>\n", p.x + p.w / 2, p.y + p.h + 28);
        fprintf(f, "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='#444' "
                   "stroke-dasharray='5,4'/>\n", px(&p, 1), py(&p, 1), px(&p, p.x1),
                py(&p, p.x1 < p.y1 ? p.x1 : p.y1));
        if (!one) continue;
        for (int q = 0; q <= PH_ITER; q++) {
            fprintf(f, "<polyline fill='none' stroke='%s' stroke-width='2' points='",
                    ph_colour[q]);
            for (int k = 0; k < j->n_cfg; k++)
                if (j->c[k].ok && j->c[k].units > 0)
                    fprintf(f, "%.1f,%.1f ", px(&p, j->c[k].units),
                            py(&p, one->med[q] / j->c[k].med[q]));
            fprintf(f, "'/>\n");
            for (int k = 0; k < j->n_cfg; k++)
                if (j->c[k].ok && j->c[k].units > 0)
                    fprintf(f, "<circle cx='%.1f' cy='%.1f' r='3' fill='%s'/>\n",
                            px(&p, j->c[k].units), py(&p, one->med[q] / j->c[k].med[q]),
                            ph_colour[q]);
        }
    }
    const char *names[6] = {"triangulate", "cells", "centroids", "move", "iteration", "ideal"};
    const char *cols6[6] = {ph_colour[0], ph_colour[1], ph_colour[2], ph_colour[3],
                            ph_colour[4], "#444"};
    legend(f, MARGIN_L, H - 20, 6, names, cols6, 1);
    fprintf(f, "</svg>\n");
    fclose(f);
}

static void svg_phases(const char *dir, const job *jobs, int n_jobs, int cols)
{
    int rows = (n_jobs + cols - 1) / cols;
    double W, H;
    FILE *f = svg_open(dir, "phases.svg", cols, rows, &W, &H,
                       "Median phase times per iteration (s), serial path and OpenCL on k units");
    if (!f) return;
    for (int ji = 0; ji < n_jobs; ji++) {
        const job *j = &jobs[ji];
        double ymax = 0;
        int nb = 0;
        for (int k = 0; k < j->n_cfg; k++)
            if (j->c[k].ok) {
                nb++;
                if (phase_sum(&j->c[k]) > ymax) ymax = phase_sum(&j->c[k]);
            }
        panel p = {MARGIN_L + (ji % cols) * (PW + GAP_X), MARGIN_T + (ji / cols) * (PH + GAP_Y),
                   PW, PH, 0, nb > 0 ? nb : 1, 0, ymax > 0 ? ymax * 1.15 : 1};
        char t[128];
        job_title(j, t, sizeof t);
        svg_axes(f, &p, t, "seconds", 0);
        int b = 0;
        for (int k = 0; k < j->n_cfg; k++) {
            const cfg *c = &j->c[k];
            if (!c->ok) continue;
            double bw = p.w / nb * 0.7, x = px(&p, b + 0.15), acc = 0;
            for (int q = 0; q < 4; q++) {
                double y0 = py(&p, acc), y1 = py(&p, acc + c->med[q]);
                fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='%s'/>\n",
                        x, y1, bw, y0 - y1, ph_colour[q]);
                acc += c->med[q];
            }
            fprintf(f, "<text x='%.1f' y='%.1f' text-anchor='middle' font-size='10'>%.3g</text>\n",
                    x + bw / 2, py(&p, acc) - 3, acc);
            char lab[32];
            if (c->units) snprintf(lab, sizeof lab, "CL %d", c->units);
            else snprintf(lab, sizeof lab, "serial");
            fprintf(f, "<text x='%.1f' y='%.1f' text-anchor='middle' font-size='10'>%s</text>\n",
                    x + bw / 2, p.y + p.h + 14, lab);
            b++;
        }
    }
    const char *names[4] = {"triangulate", "cells", "centroids", "move"};
    const char *cols4[4] = {ph_colour[0], ph_colour[1], ph_colour[2], ph_colour[3]};
    legend(f, MARGIN_L, H - 20, 4, names, cols4, 0);
    fprintf(f, "</svg>\n");
    fclose(f);
}

/* ---- report ---- */

static void write_csv(FILE *f, const job *j, int iters)
{
    const cfg *one = find_units(j, 1), *ser = find_units(j, 0);
    for (int k = 0; k < j->n_cfg; k++) {
        const cfg *c = &j->c[k];
        if (!c->ok) continue;
        for (int q = 0; q < N_PH; q++) {
            fprintf(f, "%s,\"%s\",%s,%zu,%d,%d,%d,%s,%d,%s,%.6g,%.6g,%d,", j->name, j->expr,
                    norm_str(j->norm), j->n, j->degree, iters, j->reps,
                    c->units ? "opencl" : "serial", c->units, ph_name[q], c->med[q],
                    c->min[q], c->n_samples);
            if (one && c->units > 0)
                fprintf(f, "%.4f,%.4f,", one->med[q] / c->med[q],
                        one->med[q] / c->med[q] / c->units);
            else fprintf(f, ",,");
            if (ser) fprintf(f, "%.4f\n", ser->med[q] / c->med[q]);
            else fprintf(f, "\n");
        }
    }
}

static void print_job(const job *j, int iters)
{
    char t[160];
    job_title(j, t, sizeof t);
    const cfg *one = find_units(j, 1), *ser = find_units(j, 0);
    printf("### %s\n\n", t);
    if (ser) printf("%d runs of %d iterations a configuration, medians over %d "
                    "iterations; seconds.\n\n", j->reps, iters, ser->n_samples);
    printf("| path | units | triangulate | cells | centroids | move | iteration | "
           "CPU / wall | centroids vs serial C | centroids vs 1 CU (eff.) | "
           "iteration vs serial | iteration vs 1 CU (eff.) |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < j->n_cfg; k++) {
        const cfg *c = &j->c[k];
        if (!c->ok) continue;
        printf("| %s | %d | %.4f | %.4f | %.4f | %.4f | %.4f | %.2f |", c->units ? "OpenCL" : "serial C",
               c->units ? c->units : 1, c->med[PH_TRI], c->med[PH_CELLS], c->med[PH_CENT],
               c->med[PH_MOVE], c->med[PH_ITER], c->med[PH_CPU] / c->med[PH_ITER]);
        if (ser) printf(" %.2fx |", ser->med[PH_CENT] / c->med[PH_CENT]);
        else printf(" - |");
        if (one && c->units > 0)
            printf(" %.2fx (%.0f%%) |", one->med[PH_CENT] / c->med[PH_CENT],
                   100 * one->med[PH_CENT] / c->med[PH_CENT] / c->units);
        else printf(" - |");
        if (ser) printf(" %.2fx |", ser->med[PH_ITER] / c->med[PH_ITER]);
        else printf(" - |");
        if (one && c->units > 0)
            printf(" %.2fx (%.0f%%) |\n", one->med[PH_ITER] / c->med[PH_ITER],
                   100 * one->med[PH_ITER] / c->med[PH_ITER] / c->units);
        else printf(" - |\n");
    }
    printf("\n");
    /* Amdahl: the serial phases, measured on the configuration itself. */
    const cfg *best = NULL;
    for (int k = 0; k < j->n_cfg; k++)
        if (j->c[k].ok && j->c[k].units > 0 && (!best || j->c[k].units > best->units))
            best = &j->c[k];
    if (ser) {
        double r = rest_time(ser), tot = phase_sum(ser);
        printf("- Serial path: the serial phases (triangulate + cells + move) take "
               "%.3f s of %.3f s (%.0f%%); with centroids for free an iteration "
               "could be at most %.2fx faster (Amdahl bound over the serial path).\n",
               r, tot, 100 * r / tot, tot / r);
    }
    if (one) {
        double r = serial_time(one), tot = phase_sum(one);
        printf("- OpenCL, 1 CU: serial phases (triangulate + move) %.3f s of %.3f s (%.0f%% "
               "serial fraction; cells and centroids are shared out); Amdahl bound on the "
               "iteration over 1 CU: %.2fx for any number of units",
               r, tot, 100 * r / tot, tot / r);
        if (best && best->units > 1)
            printf(", %.2fx predicted at %d CUs (measured %.2fx)",
                   tot / (r + (one->med[PH_CELLS] + one->med[PH_CENT]) / best->units), best->units,
                   one->med[PH_ITER] / best->med[PH_ITER]);
        printf(".\n");
    }
    if (best) {
        double r = serial_time(best), tot = phase_sum(best);
        printf("- At %d CU%s the iteration is %s: the serial phases are %.0f%% "
               "of it (triangulate %.0f%%, move %.0f%%), cells (on %d thread%s) %.0f%%, "
               "centroids %.0f%%.\n",
               best->units, best->units == 1 ? "" : "s",
               r >= best->med[PH_CENT] + best->med[PH_CELLS] ? "bound by the serial phases"
                                                              : "still dominated by the shared-out phases",
               100 * r / tot, 100 * best->med[PH_TRI] / tot, 100 * best->med[PH_MOVE] / tot,
               best->units, best->units == 1 ? "" : "s", 100 * best->med[PH_CELLS] / tot,
               100 * best->med[PH_CENT] / tot);
        printf("- Device: %s; the density %s.\n", best->backend,
               j->vectorised < 0  ? "was not compiled"
               : j->vectorised    ? "runs over vectors of cells in the kernel"
                                  : "fell back to one call a lane in the kernel (slower)");
    }
    printf("\n");
    fflush(stdout);
}

static void print_targets(const job *jobs, int n_jobs)
{
    printf("### Targets\n\n"
           "At N = 1e6, double precision: the OpenCL centroid phase on 2 compute units "
           ">= 8x faster than the serial C centroid phase, and >= 1.8x faster on 2 "
           "units than on 1.\n\n");
    printf("| job | serial C / CL 2 CU (>= 8x) | CL 1 CU / CL 2 CU (>= 1.8x) |\n|---|---|---|\n");
    int any = 0;
    for (int ji = 0; ji < n_jobs; ji++) {
        const job *j = &jobs[ji];
        if (j->n != 1000000) continue;
        const cfg *ser = find_units(j, 0), *one = find_units(j, 1), *two = find_units(j, 2);
        char t[160];
        job_title(j, t, sizeof t);
        if (!ser || !one || !two) {
            printf("| %s | not measured (needs a device with 2 compute units) | - |\n", t);
            any = 1;
            continue;
        }
        double a = ser->med[PH_CENT] / two->med[PH_CENT];
        double b = one->med[PH_CENT] / two->med[PH_CENT];
        printf("| %s | %.2fx %s | %.2fx %s |\n", t, a, a >= 8 ? "met" : "NOT met", b,
               b >= 1.8 ? "met" : "NOT met");
        any = 1;
    }
    if (!any) printf("| (no job at N = 1e6 in this run) | - | - |\n");
    printf("\n");
}

int main(int argc, char **argv)
{
    const char *q = getenv("BENCH_QUICK");
    int quick = q && *q && strcmp(q, "0") != 0;
    double sz[MAX_SIZES] = {1e5, 1e6};
    int n_sizes = quick ? 1 : 2;
    if (quick) sz[0] = 5000;
    int given = parse_list(getenv("BENCH_SIZES"), sz, MAX_SIZES);
    if (given > 0) n_sizes = given;
    int iters = env_int("BENCH_ITERS", quick ? 4 : 20, 2, 100000);
    int reps_env = env_int("BENCH_REPS", 0, 1, 1000);
    int reps_def = quick ? 2 : 3;

    /* output directory */
    char dir[4096];
    const char *o = getenv("BENCH_OUT");
    if (o && *o) snprintf(dir, sizeof dir, "%s", o);
    else if (argc > 1) snprintf(dir, sizeof dir, "%s", argv[1]);
    else {
        const char *slash = strrchr(argv[0], '/');
        int len = slash ? (int)(slash - argv[0]) : 1;
        snprintf(dir, sizeof dir, "%.*s/scaling", len, slash ? argv[0] : ".");
    }
    if (make_dirs(dir) != 0) {
        fprintf(stderr, "bench_scaling: cannot create %s: %s\n", dir, strerror(errno));
        return 1;
    }

    printf("## Strong scaling of a Lloyd run (bench_scaling)\n\n");
    printf("Load average (1 min) at the start: %.2f. The machine may be shared: "
           "wall times include other jobs' load; *CPU / wall* is process CPU "
           "time (all threads) over wall time per iteration.\n\n", load_avg());

    /* OpenCL: set the cache directory before any cl* call, then open the
     * whole device once to learn its compute units. */
    char why[4096] = "";
    int units_all = 0, have_cl = 0;
    char dev_name[512] = "";
    cvt_density *probe_rho = NULL;
    cvt_density_error derr;
    if (cvt_density_new("cross", CVT_FIELD_SIZE, NULL, &probe_rho, &derr) != CVT_OK) return 1;
    if (cvt_cl_env_prepare(0, why, sizeof why) == CVT_OK) {
        cvt_cl_options op = cvt_cl_options_default();
        op.rho = probe_rho;
        cvt_cl_ctx *ctx = NULL;
        if (cvt_cl_new(&op, &ctx, why, sizeof why) == CVT_OK) {
            have_cl = 1;
            units_all = cvt_cl_units(ctx);
            snprintf(dev_name, sizeof dev_name, "%s", cvt_cl_device_name(ctx));
            cvt_cl_delete(ctx);
            cl_pause();
        }
    }
    cvt_density_delete(probe_rho);
    if (have_cl) {
        /* cvt_lloyd_new passes threads to cvt_cl_env_prepare, which would
         * set POCL_MAX_PTHREAD_COUNT for the whole process; pinning it to
         * the full count here keeps fewer units on device fission. */
        char v[32];
        snprintf(v, sizeof v, "%d", units_all);
        setenv("POCL_MAX_PTHREAD_COUNT", v, 0);
        printf("OpenCL device: %s.\n\n", dev_name);
    } else {
        printf("**OpenCL configurations skipped: no usable OpenCL device (%s).** "
               "Only the serial path is measured.\n\n", why);
    }

    int units[MAX_UNITS], n_units = 0;
    if (have_cl) {
        double ul[MAX_UNITS];
        int nu = parse_list(getenv("BENCH_UNITS"), ul, MAX_UNITS);
        if (nu > 0) {
            for (int k = 0; k < nu; k++)
                if ((int)ul[k] <= units_all) units[n_units++] = (int)ul[k];
        } else if (units_all <= 8) {
            for (int u = 1; u <= units_all; u++) units[n_units++] = u;
        } else {
            for (int u = 1; u < units_all && n_units < MAX_UNITS - 1; u *= 2)
                units[n_units++] = u;
            units[n_units++] = units_all;
        }
    }

    static job jobs[MAX_JOBS];
    int n_jobs = 0;
    for (int si = 0; si < n_sizes; si++) {
        size_t n = (size_t)(sz[si] + 0.5);
        for (int k = 0; k < 3; k++) {
            job *j = &jobs[n_jobs++];
            memset(j, 0, sizeof *j);
            j->n = n;
            j->name = k < 2 ? "cross" : "heavy";
            j->expr = k < 2 ? "cross" : HEAVY_SIZE;
            j->norm = k == 1 ? CVT_NORM_LINF : CVT_NORM_L2;
            j->degree = k < 2 ? 5 : 10;
            /* L-inf and heavy runs at 1e6 take seconds an iteration: one
             * run of ITERS iterations each (still ITERS - 1 samples) */
            j->reps = reps_env ? reps_env : (k > 0 && n >= 500000) ? 1 : reps_def;
            j->c[j->n_cfg++].units = 0;
            for (int u = 0; u < n_units; u++) j->c[j->n_cfg++].units = units[u];
        }
    }
    printf("Jobs: unit square, random initial generators (seed 1); *cross* is the "
           "built-in size field, *heavy* the size field `%s` (quadrature degree 10, "
           "where the centroid phase dominates). Iteration 1 of every run is a "
           "warm-up and left out. The centroid phase runs on the OpenCL "
           "device, and with u compute units the cells are built on u threads "
           "(--cell-threads u; the serial path builds them on one); triangulate "
           "and move are serial C.\n\n", HEAVY_SIZE);
    fflush(stdout);

    int max_samples = 0;
    for (int ji = 0; ji < n_jobs; ji++)
        if (jobs[ji].reps * iters > max_samples) max_samples = jobs[ji].reps * iters;
    samples s[N_PH];
    for (int k = 0; k < N_PH; k++) {
        s[k].v = malloc((size_t)max_samples * sizeof(double));
        s[k].cap = max_samples;
        if (!s[k].v) return 1;
    }

    char csv_path[4200];
    snprintf(csv_path, sizeof csv_path, "%s/scaling.csv", dir);
    FILE *csv = fopen(csv_path, "w");
    if (!csv) {
        fprintf(stderr, "bench_scaling: %s: %s\n", csv_path, strerror(errno));
        return 1;
    }
    fprintf(csv, "job,size_field,norm,n,degree,iters,reps,path,units,phase,median_s,min_s,"
                 "samples,speedup_vs_1cu,efficiency,speedup_vs_serial\n");

    cvt_domain dom;
    cvt_domain_init(&dom, NULL);
    if (cvt_domain_box(&dom, 0, 0, 1, 1) != CVT_OK) return 1;
    int failed = 0;
    for (int ji = 0; ji < n_jobs; ji++) {
        job *j = &jobs[ji];
        cvt_density *rho = NULL;
        if (cvt_density_new(j->expr, CVT_FIELD_SIZE, NULL, &rho, &derr) != CVT_OK) {
            fprintf(stderr, "bench_scaling: %s: column %d: %s\n", j->expr, derr.column,
                    derr.message);
            return 1;
        }
        j->vectorised = -1;
        if (have_cl) {
            cvt_cl_options op = cvt_cl_options_default();
            op.rho = rho;
            op.degree = j->degree;
            cvt_cl_ctx *ctx = NULL;
            if (cvt_cl_new(&op, &ctx, why, sizeof why) == CVT_OK) {
                j->vectorised = cvt_cl_density_vectorised(ctx);
                cvt_cl_delete(ctx);
                cl_pause();
            }
        }
        double *xy = NULL;
        if (cvt_lloyd_sample(&dom, rho, j->n, 1, NULL, &xy) != CVT_OK) {
            fprintf(stderr, "bench_scaling: sampling %zu points failed\n", j->n);
            return 1;
        }
        for (int k = 0; k < j->n_cfg; k++) {
            fprintf(stderr, "bench_scaling: %s %s N=%zu, %s %d\n", j->name, norm_str(j->norm),
                    j->n, j->c[k].units ? "OpenCL units" : "serial", j->c[k].units);
            if (!run_cfg(j, &dom, rho, xy, iters, &j->c[k], s)) failed = 1;
        }
        print_job(j, iters);
        if (have_cl && n_units > 0) centroid_breakdown(j, &dom, rho, xy, units, n_units);
        cvt_free(NULL, xy);
        cvt_density_delete(rho);
        write_csv(csv, j, iters);
        fflush(csv);
    }
    if (fclose(csv) != 0) failed = 1;
    print_targets(jobs, n_jobs);
    svg_speedup(dir, jobs, n_jobs, 3, n_units ? units[n_units - 1] : 1);
    svg_phases(dir, jobs, n_jobs, 3);
    printf("Files: scaling.csv, speedup.svg, phases.svg in the output directory. "
           "Load average (1 min) at the end: %.2f.\n\n", load_avg());
    for (int k = 0; k < N_PH; k++) free(s[k].v);
    cvt_domain_free(&dom);
    return failed;
}
