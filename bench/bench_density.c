/* bench_density: cost of evaluating a compiled density, against the same
 * expression written in C and compiled with this file's flags.
 *
 * For each expression and block length it evaluates 2^16 fixed points block
 * by block, many times, and prints the best time per point in ns for the
 * stack machine (cvt_density_eval) and for the C function, and their ratio.
 * The C baselines take the same block interface (a loop over n points), so
 * the comparison is the one the integrators face.
 *
 * Usage: bench_density [repeats]   (default 100)
 */
#include "cvt_density.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define NPTS (1 << 16)

typedef void (*block_fn)(size_t n, const double *x, const double *y,
                         double *rho);

/* the built-in "cross" size field, rho = h^-4 */
static void cross_c(size_t n, const double *x, const double *y, double *rho)
{
    for (size_t i = 0; i < n; i++) {
        double h = 0.01 + 0.2 * fmin(fabs(x[i] - 0.5), fabs(y[i] - 0.5));
        double h2 = h * h;
        rho[i] = 1.0 / (h2 * h2);
    }
}

/* the same, as someone tuning by hand would write it (no call to fmin) */
static void cross_tuned(size_t n, const double *x, const double *y,
                        double *rho)
{
    for (size_t i = 0; i < n; i++) {
        double a = fabs(x[i] - 0.5), b = fabs(y[i] - 0.5);
        double h = 0.01 + 0.2 * (a < b ? a : b);
        double h2 = h * h;
        rho[i] = 1.0 / (h2 * h2);
    }
}

#define RATIONAL "1 + 4*x*y*(1 - x)*(1 - y) / (0.1 + (x - 0.5)^2 + (y - 0.5)^2)"
static void rational_c(size_t n, const double *x, const double *y,
                       double *rho)
{
    for (size_t i = 0; i < n; i++) {
        double a = x[i] - 0.5, b = y[i] - 0.5;
        rho[i] = 1 + 4 * x[i] * y[i] * (1 - x[i]) * (1 - y[i]) /
                         (0.1 + a * a + b * b);
    }
}

#define HEAVY                                                                 \
    "1 + 10*exp(-50*((x - 0.3)^2 + (y - 0.6)^2)) + "                          \
    "5*exp(-20*((x - 0.7)^2 + (y - 0.2)^2)) + 2*sin(6*x)*cos(4*y) + "         \
    "sin(3*x*y)^2"
static void heavy_c(size_t n, const double *x, const double *y, double *rho)
{
    for (size_t i = 0; i < n; i++) {
        double a = x[i] - 0.3, b = y[i] - 0.6, c = x[i] - 0.7, d = y[i] - 0.2;
        double s = sin(3 * x[i] * y[i]);
        rho[i] = 1 + 10 * exp(-50 * (a * a + b * b)) +
                 5 * exp(-20 * (c * c + d * d)) +
                 2 * sin(6 * x[i]) * cos(4 * y[i]) + s * s;
    }
}

typedef struct bench_case {
    const char *name, *text;
    cvt_field_kind kind;
    block_fn c;
} bench_case;

static double *px, *py, *out;
static volatile double sink;

static double run_once(const cvt_density *d, block_fn f, size_t block)
{
    double t0 = cvt_now();
    for (size_t i = 0; i < NPTS; i += block) {
        if (d)
            cvt_density_eval(d, block, px + i, py + i, out + i);
        else
            f(block, px + i, py + i, out + i);
    }
    double t = cvt_now() - t0;
    sink += out[block];
    return t;
}

/* Best of `repeats` runs each, the two interleaved so that both see the
 * same machine (a shared machine's speed drifts between runs). */
static void time_both(const cvt_density *d, block_fn f, size_t block,
                      int repeats, double *t_machine, double *t_c)
{
    double bm = 1e30, bc = 1e30;
    for (int r = 0; r < repeats; r++) {
        double tm = run_once(d, NULL, block), tc = run_once(NULL, f, block);
        if (tm < bm) bm = tm;
        if (tc < bc) bc = tc;
    }
    *t_machine = bm / NPTS * 1e9;
    *t_c = bc / NPTS * 1e9;
}

int main(int argc, char **argv)
{
    int repeats = argc > 1 ? atoi(argv[1]) : 100;
    if (repeats < 1) repeats = 1;
    px = malloc(NPTS * sizeof *px);
    py = malloc(NPTS * sizeof *py);
    out = malloc(NPTS * sizeof *out);
    double *ref = malloc(NPTS * sizeof *ref);
    if (!px || !py || !out || !ref) return 1;
    cvt_rng r;
    cvt_rng_seed(&r, 7);
    for (size_t i = 0; i < NPTS; i++) {
        px[i] = cvt_rng_uniform(&r);
        py[i] = cvt_rng_uniform(&r);
    }
    const bench_case cases[] = {
        {"cross (vs C with fmin)", "cross", CVT_FIELD_SIZE, cross_c},
        {"cross (vs C without fmin)", "cross", CVT_FIELD_SIZE, cross_tuned},
        {"rational", RATIONAL, CVT_FIELD_DENSITY, rational_c},
        {"heavy (exp, sin, cos)", HEAVY, CVT_FIELD_DENSITY, heavy_c},
    };
    static const size_t blocks[] = {64, 256};
    printf("## Density evaluation: block stack machine vs compiled C (bench_density)\n\n"
           "Nanoseconds per point, the expression compiled by cvt (`machine`) against the "
           "same\nexpression written in C and compiled by gcc (`C`), in blocks of 64 and 256 "
           "points.\n\n```\n");
    printf("%-28s %6s %10s %10s %7s\n", "expression", "block", "machine",
           "C", "ratio");
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        cvt_density *d = NULL;
        cvt_density_error err;
        if (cvt_density_new(cases[c].text, cases[c].kind, NULL, &d, &err)) {
            fprintf(stderr, "%s: column %d: %s\n", cases[c].name, err.column,
                    err.message);
            return 1;
        }
        /* both compute the same numbers (to rounding) */
        cvt_density_eval(d, 256, px, py, out);
        cases[c].c(256, px, py, ref);
        for (size_t i = 0; i < 256; i++)
            if (fabs(out[i] - ref[i]) > 1e-12 * fabs(ref[i])) {
                fprintf(stderr, "%s: point %zu: %.17g vs %.17g\n",
                        cases[c].name, i, out[i], ref[i]);
                return 1;
            }
        for (size_t b = 0; b < 2; b++) {
            double tm, tc;
            time_both(d, cases[c].c, blocks[b], repeats, &tm, &tc);
            printf("%-28s %6zu %8.2fns %8.2fns %7.2f\n", cases[c].name,
                   blocks[b], tm, tc, tm / tc);
        }
        cvt_density_delete(d);
    }
    printf("```\n\n");
    free(px);
    free(py);
    free(out);
    free(ref);
    return 0;
}
