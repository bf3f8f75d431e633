/* bench_dt: the L2 Delaunay triangulation (cvt_dt) against its targets and
 * against libqhull on the same points.
 *
 * Point sets (fixed seeds): uniform in the unit square at 1e4 .. 4e6,
 * gaussian clusters, an integer grid (every cell cocircular: symbolic ties
 * everywhere), and two "Lloyd-like" well-spaced sets: a jittered grid, and
 * the same grid with its outer ring exactly on the square's sides (the
 * boundary generators of a conforming CVT, which slide along the sides).
 *
 * Figures: points per second of a first build (a fresh structure, so its
 * allocation is included; median of RUNS), of a rebuild after every point
 * moved by up to 1% of the local spacing (median of RUNS rounds, with how
 * many the flip repair did and how many needed re-insertion), peak memory
 * (the triangulation's live bytes at their peak, through a counting
 * allocator, plus 16 bytes a point for the caller's coordinates), and the
 * speed of qhull ("d Qt Qbb Qc Qz", construction only, freeing excluded) on
 * the same points as a ratio, and for every set but the renumbered one the
 * L-infinity build (cvt_insquare, the same code path; one run on the lines,
 * which take seconds) as a time ratio to the L2 one, checked
 * with cvt_dt_check up to 1e6, and the work per point of both builds (walk
 * steps, predicate calls, L-inf cavity shrinks and flips).  qhull runs up to
 * 1e6 points, once at 1e6.
 * BENCH_QUICK=1: small sizes only, a smoke test.  Prints a markdown section.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <libqhull_r/qhull_ra.h>

#include "cvt_dt.h"

enum { RUNS = 5 };

/* CPU seconds of the calling thread: the triangulation and qhull are both
 * serial, and CPU time stays meaningful on a machine shared with other
 * jobs, where wall-clock time does not. */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* targets stated in the project brief */
#define TARGET_BUILD 2.0e6   /* points/s, first build at 1e6 */
#define TARGET_REBUILD 3.0e6 /* points/s, rebuild after small moves */
#define TARGET_BYTES 150.0   /* bytes a point, coordinates included */
#define TARGET_LINF 1.3      /* L-inf build time over L2 build time */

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

/* ---- a counting allocator: live bytes, their peak, and calls ---- */

typedef struct counter {
    size_t live, peak, calls;
} counter;

/* Each block carries its size in a 16-byte header (keeps malloc's
 * alignment), since cvt_free does not pass it. */
#define HDR 16

static void note(counter *c, size_t add, size_t sub)
{
    c->live = c->live + add - sub;
    if (c->live > c->peak) c->peak = c->live;
}

static void *c_alloc(void *ctx, size_t size)
{
    char *p = malloc(size + HDR);
    if (!p) return NULL;
    *(size_t *)(void *)p = size;
    counter *c = ctx;
    c->calls++;
    note(c, size, 0);
    return p + HDR;
}

/* Counted as the C library does it for large blocks (in place, or by
 * remapping pages): the old and the new block are not both live. */
static void *c_realloc(void *ctx, void *q, size_t old_size, size_t new_size)
{
    (void)old_size;
    char *p = q ? (char *)q - HDR : NULL;
    size_t had = p ? *(size_t *)(void *)p : 0;
    char *r = realloc(p, new_size + HDR);
    if (!r) return NULL;
    *(size_t *)(void *)r = new_size;
    counter *c = ctx;
    c->calls++;
    note(c, new_size, had);
    return r + HDR;
}

static void c_free(void *ctx, void *q)
{
    char *p = (char *)q - HDR;
    note(ctx, 0, *(size_t *)(void *)p);
    free(p);
}

/* ---- point sets ---- */

typedef enum {
    SET_UNIFORM, SET_UNIFORM_SORTED, SET_CLUSTERED, SET_LINES, SET_GRID, SET_JITTER,
    SET_BOUNDARY
} set_kind;
static const char *set_name[] = {"uniform", "uniform, numbered in Hilbert order",
                                 "gaussian clusters", "ten vertical lines", "integer grid",
                                 "jittered grid (Lloyd-like)",
                                 "jittered grid, boundary on the square"};

typedef struct pset {
    set_kind kind;
    size_t n, side; /* side: grid sets */
    double *xy;
    double spacing; /* typical distance between neighbours */
} pset;

static void make_set(pset *s, set_kind kind, size_t n, uint64_t seed)
{
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    s->kind = kind;
    s->side = 0;
    if (kind == SET_GRID || kind == SET_JITTER || kind == SET_BOUNDARY) {
        s->side = (size_t)llround(sqrt((double)n));
        n = s->side * s->side;
    }
    s->n = n;
    s->xy = malloc(2 * n * sizeof *s->xy);
    double *xy = s->xy;
    s->spacing = 1.0 / sqrt((double)n);
    switch (kind) {
    case SET_UNIFORM:
        for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&r);
        break;
    case SET_UNIFORM_SORTED: {
        /* the same points renumbered in the triangulation's own insertion
         * order: shows what the order of the caller's array costs (cache
         * misses on coordinates and per-vertex arrays) */
        for (size_t i = 0; i < 2 * n; i++) xy[i] = cvt_rng_uniform(&r);
        cvt_dt dt;
        cvt_dt_init(&dt, CVT_NORM_L2, NULL);
        double *t = malloc(2 * n * sizeof *t);
        if (cvt_dt_build(&dt, xy, n) == CVT_OK) {
            for (size_t i = 0; i < n; i++) {
                t[2 * i] = xy[2 * (size_t)dt.order[i]];
                t[2 * i + 1] = xy[2 * (size_t)dt.order[i] + 1];
            }
            memcpy(xy, t, 2 * n * sizeof *t);
        }
        free(t);
        cvt_dt_free(&dt);
        break;
    }
    case SET_LINES:
        /* x on one of ten lines, y uniform: shared coordinates everywhere,
         * the L-inf triangulation's hardest case (its settling pass) */
        for (size_t i = 0; i < n; i++) {
            xy[2 * i] = 0.05 + 0.1 * (double)(cvt_rng_next(&r) % 10);
            xy[2 * i + 1] = cvt_rng_uniform(&r);
        }
        break;
    case SET_CLUSTERED: {
        /* 20 gaussian clusters, standard deviations 0.002 .. 0.2 */
        double cx[20], cy[20], sd[20];
        for (int c = 0; c < 20; c++) {
            cx[c] = cvt_rng_uniform(&r), cy[c] = cvt_rng_uniform(&r);
            sd[c] = 0.002 * pow(100.0, cvt_rng_uniform(&r));
        }
        for (size_t i = 0; i < n; i++) {
            int c = (int)(cvt_rng_next(&r) % 20);
            double u = 1.0 - cvt_rng_uniform(&r), v = cvt_rng_uniform(&r);
            double rad = sd[c] * sqrt(-2.0 * log(u)), a = 6.283185307179586 * v;
            xy[2 * i] = cx[c] + rad * cos(a), xy[2 * i + 1] = cy[c] + rad * sin(a);
        }
        break;
    }
    case SET_GRID:
    case SET_JITTER:
    case SET_BOUNDARY:
        s->spacing = 1.0;
        for (size_t i = 0; i < n; i++) {
            size_t ix = i % s->side, iy = i / s->side;
            double jx = 0, jy = 0;
            int edge = ix == 0 || iy == 0 || ix == s->side - 1 || iy == s->side - 1;
            if (kind == SET_JITTER || (kind == SET_BOUNDARY && !edge)) {
                jx = 0.3 * (cvt_rng_uniform(&r) - 0.5);
                jy = 0.3 * (cvt_rng_uniform(&r) - 0.5);
            }
            xy[2 * i] = (double)ix + jx, xy[2 * i + 1] = (double)iy + jy;
        }
        break;
    }
}

/* Moves every point by up to +-0.5% of the spacing per coordinate (1% in
 * all); boundary points of SET_BOUNDARY slide along their side, corners
 * stay. */
static void move_set(pset *s, cvt_rng *r)
{
    double m = 0.01 * s->spacing;
    for (size_t i = 0; i < s->n; i++) {
        double dx = m * (cvt_rng_uniform(r) - 0.5), dy = m * (cvt_rng_uniform(r) - 0.5);
        if (s->kind == SET_BOUNDARY) {
            size_t ix = i % s->side, iy = i / s->side;
            if (ix == 0 || ix == s->side - 1) dx = 0;
            if (iy == 0 || iy == s->side - 1) dy = 0;
        }
        s->xy[2 * i] += dx, s->xy[2 * i + 1] += dy;
    }
}

/* ---- qhull ---- */

/* Seconds qhull takes to triangulate the points, or -1 on failure. */
static double time_qhull(const double *xy, size_t n)
{
    qhT qh_qh;
    qhT *qh = &qh_qh;
    QHULL_LIB_CHECK
    qh_zero(qh, stderr);
    char cmd[] = "qhull d Qt Qbb Qc Qz";
    double t0 = cpu_now();
    int code = qh_new_qhull(qh, 2, (int)n, (coordT *)(void *)xy, False, cmd, NULL, stderr);
    if (code == 0 && qh->TRIangulate && !qh->hasTriangulation) qh_triangulate(qh);
    double t = cpu_now() - t0;
    qh_freeqhull(qh, !qh_ALL);
    int curlong, totlong;
    qh_memfreeshort(qh, &curlong, &totlong);
    return code == 0 ? t : -1.0;
}

/* ---- one row ---- */

typedef struct row {
    double build, sort_share, rebuild, bytes, qhull, linf, reinserted;
    /* per point, first build: walk steps, orient2d, conflict tests
     * (incircle or in-square), cavity shrinks and flips; [0] L2, [1] L-inf */
    double walk[2], orient[2], tests[2], shrinks[2], flips[2];
    size_t calls;
    int rep, rounds;
    int ok;
} row;

/* The work counts of a build, per point, into out's column `linf`. */
static void counts_of(const cvt_dt *dt, size_t n, int linf, row *out)
{
    const cvt_dt_stats *st = &dt->stats;
    double d = (double)n;
    out->walk[linf] = (double)st->walk_steps / d;
    out->orient[linf] = (double)st->pred.orient / d;
    out->tests[linf] = (double)(linf ? st->pred.insquare : st->pred.incircle) / d;
    out->shrinks[linf] = (double)st->cavity_shrinks / d;
    out->flips[linf] = (double)st->flips / d;
}

static int bench_set(set_kind kind, size_t n, int do_rebuild, int qhull_runs,
                     uint64_t seed, row *out)
{
    pset s;
    make_set(&s, kind, n, seed);
    n = s.n;
    memset(out, 0, sizeof *out);
    out->ok = 1;
    int runs = n >= 4000000 ? 3 : RUNS;
    double tb[RUNS], share[RUNS];
    counter cnt = {0, 0, 0};
    cvt_allocator a = {c_alloc, c_realloc, c_free, &cnt};
    for (int k = 0; k < runs; k++) {
        cvt_dt dt;
        cnt = (counter){0, 0, 0};
        cvt_dt_init(&dt, CVT_NORM_L2, &a);
        double t0 = cpu_now();
        cvt_status st = cvt_dt_build(&dt, s.xy, n);
        tb[k] = cpu_now() - t0;
        if (st != CVT_OK) {
            fprintf(stderr, "bench_dt: %s n=%zu: build: %s %s\n", set_name[kind], n,
                    cvt_status_str(st), cvt_last_internal_error());
            cvt_dt_free(&dt);
            free(s.xy);
            return 0;
        }
        /* t_sort and t_insert are wall-clock: their ratio is what counts */
        share[k] = dt.stats.t_sort / (dt.stats.t_sort + dt.stats.t_insert);
        if (k == 0) counts_of(&dt, n, 0, out);
        if (k == 0 && n <= 1000000) {
            char why[200];
            if (cvt_dt_check(&dt, why, sizeof why) != CVT_OK) {
                fprintf(stderr, "bench_dt: %s n=%zu: check: %s\n", set_name[kind], n, why);
                out->ok = 0;
            }
        }
        cvt_dt_free(&dt);
    }
    out->build = (double)n / median(tb, runs);
    out->sort_share = median(share, runs);
    out->bytes = (double)cnt.peak / (double)n + 16.0;
    out->calls = cnt.calls;

    if (do_rebuild) {
        cvt_dt dt;
        cvt_dt_init(&dt, CVT_NORM_L2, NULL);
        cvt_status st = cvt_dt_build(&dt, s.xy, n);
        cvt_rng r;
        cvt_rng_seed(&r, seed + 99);
        double tr[RUNS];
        out->rounds = runs;
        for (int k = 0; k < runs && st == CVT_OK; k++) {
            move_set(&s, &r);
            double t0 = cpu_now();
            st = cvt_dt_rebuild(&dt, s.xy);
            tr[k] = cpu_now() - t0;
            out->rep += dt.stats.repaired;
            out->reinserted += (double)dt.stats.n_reinserted / runs;
        }
        if (st != CVT_OK) {
            fprintf(stderr, "bench_dt: %s n=%zu: rebuild: %s %s\n", set_name[kind], n,
                    cvt_status_str(st), cvt_last_internal_error());
            out->ok = 0;
        } else {
            out->rebuild = (double)n / median(tr, runs);
            char why[200];
            if (n <= 1000000 && cvt_dt_check(&dt, why, sizeof why) != CVT_OK) {
                fprintf(stderr, "bench_dt: %s n=%zu: check after rebuild: %s\n",
                        set_name[kind], n, why);
                out->ok = 0;
            }
        }
        cvt_dt_free(&dt);
    }

    if (kind != SET_UNIFORM_SORTED) {
        /* the rebuilds above moved the points: the set afresh */
        free(s.xy);
        make_set(&s, kind, n, seed);
        double tl[RUNS];
        /* the lines take seconds in L-inf: one run */
        if (kind == SET_LINES) runs = 1;
        for (int k = 0; k < runs; k++) {
            cvt_dt dt;
            cvt_dt_init(&dt, CVT_NORM_LINF, NULL);
            double t0 = cpu_now();
            cvt_status st = cvt_dt_build(&dt, s.xy, n);
            tl[k] = cpu_now() - t0;
            if (st != CVT_OK) {
                fprintf(stderr, "bench_dt: L-inf n=%zu: build: %s\n", n, cvt_status_str(st));
                cvt_dt_free(&dt);
                out->ok = 0;
                break;
            }
            if (k == 0) {
                counts_of(&dt, n, 1, out);
                char why[200];
                if (n <= 1000000 && cvt_dt_check(&dt, why, sizeof why) != CVT_OK) {
                    fprintf(stderr, "bench_dt: L-inf n=%zu: check: %s\n", n, why);
                    out->ok = 0;
                }
            }
            cvt_dt_free(&dt);
        }
        if (out->ok) out->linf = (double)n / median(tl, runs);
    }

    if (qhull_runs) {
        double tq[RUNS];
        int got = 0;
        for (int k = 0; k < qhull_runs; k++) {
            double t = time_qhull(s.xy, n);
            if (t >= 0) tq[got++] = t;
        }
        if (got) out->qhull = (double)n / median(tq, got);
    }
    free(s.xy);
    return 1;
}

static void fmt_rate(char *b, size_t len, double pts_per_s)
{
    if (pts_per_s > 0)
        snprintf(b, len, "%.2f", pts_per_s / 1e6);
    else
        snprintf(b, len, "-");
}

int main(void)
{
    const char *q = getenv("BENCH_QUICK");
    int quick = q && *q && strcmp(q, "0") != 0;

    typedef struct { set_kind kind; size_t n; int rebuild, qhull; } job;
    static const job full[] = {
        {SET_UNIFORM, 10000, 1, 3},    {SET_UNIFORM, 100000, 1, 3},
        {SET_UNIFORM, 1000000, 1, 1},  {SET_UNIFORM, 4000000, 1, 0},
        {SET_UNIFORM_SORTED, 1000000, 0, 0},
        {SET_CLUSTERED, 1000000, 1, 1}, {SET_LINES, 200000, 0, 0},
        {SET_GRID, 1000000, 1, 1},
        {SET_JITTER, 1000000, 1, 0},   {SET_BOUNDARY, 1000000, 1, 0}};
    static const job small[] = {
        {SET_UNIFORM, 1000, 1, 3},    {SET_UNIFORM, 10000, 1, 3},
        {SET_UNIFORM_SORTED, 10000, 0, 0},
        {SET_CLUSTERED, 10000, 1, 1}, {SET_LINES, 10000, 0, 0},
        {SET_GRID, 10000, 1, 1},
        {SET_JITTER, 10000, 1, 0},    {SET_BOUNDARY, 10000, 1, 0}};
    const job *jobs = quick ? small : full;
    size_t njobs = quick ? sizeof small / sizeof *small : sizeof full / sizeof *full;

    row rows[16];
    size_t nrun[16];
    int fail = 0;
    for (size_t j = 0; j < njobs; j++) {
        fprintf(stderr, "bench_dt: %s, %zu points\n", set_name[jobs[j].kind], jobs[j].n);
        if (!bench_set(jobs[j].kind, jobs[j].n, jobs[j].rebuild, jobs[j].qhull,
                       1000 + j, &rows[j]) ||
            !rows[j].ok)
            fail = 1;
        nrun[j] = jobs[j].kind <= SET_LINES
                      ? jobs[j].n
                      : (size_t)llround(sqrt((double)jobs[j].n)) *
                            (size_t)llround(sqrt((double)jobs[j].n));
    }

    printf("## Delaunay triangulation, L2 (bench_dt)%s\n\n", quick ? " — quick run" : "");
    printf("Millions of points per second, single thread, from the thread's CPU time.  Build: a first build into a "
           "fresh structure (allocation included), median of %d runs (3 at 4e6); "
           "sort: the Hilbert sort's share of it.  Rebuild: `cvt_dt_rebuild` after every "
           "point moved by up to 1%% of the local spacing, median of the same number of "
           "rounds; \"flips\" counts the rounds the flip repair did, the others re-inserted "
           "every point; \"out\": vertices taken out and put back per round (one of each "
           "triangle that turned over). "
           "Memory: peak live bytes of the triangulation's arrays per point plus 16 for the "
           "coordinates; allocs: allocator calls of one build.  qhull: `d Qt Qbb Qc Qz`, "
           "construction only.  L-inf: the L-infinity build of the same points (one run on the "
           "ten lines), and its time over the L2 build's: sets with shared coordinates "
           "cost more there (ties, and the settling pass of cvt_dt.c).\n\n", RUNS);
    printf("| points | N | build | sort | rebuild | flips | out | bytes/pt | allocs | qhull | "
           "build/qhull | L-inf | L-inf/L2 time |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (size_t j = 0; j < njobs; j++) {
        const row *r = &rows[j];
        char b[32], rb[32], qh[32], ratio[32], fl[32], li[32], lr[32], out[32];
        fmt_rate(b, sizeof b, r->build);
        fmt_rate(rb, sizeof rb, r->rebuild);
        fmt_rate(qh, sizeof qh, r->qhull);
        if (r->qhull > 0)
            snprintf(ratio, sizeof ratio, "%.1fx", r->build / r->qhull);
        else
            snprintf(ratio, sizeof ratio, "-");
        if (r->rounds) {
            snprintf(fl, sizeof fl, "%d/%d", r->rep, r->rounds);
            snprintf(out, sizeof out, "%.0f", r->reinserted);
        } else {
            snprintf(fl, sizeof fl, "-");
            snprintf(out, sizeof out, "-");
        }
        fmt_rate(li, sizeof li, r->linf);
        if (r->linf > 0)
            snprintf(lr, sizeof lr, "%.2fx", r->build / r->linf);
        else
            snprintf(lr, sizeof lr, "-");
        printf("| %s | %.0e | %s | %.0f%% | %s | %s | %s | %.1f | %zu | %s | %s | %s | %s |\n",
               set_name[jobs[j].kind], (double)nrun[j], b, 100 * r->sort_share, rb, fl, out,
               r->bytes, r->calls, qh, ratio, li, lr);
    }

    printf("\nWork per point of a first build on the uniform sets, L2 / L-inf: walk "
           "steps, orient2d tests, conflict tests (incircle / in-square, the L-inf ones "
           "including the flips after insertion), cavity shrinks and in-square flips "
           "(L-inf only).\n\n");
    printf("| N | walk | orient2d | conflict tests | shrinks | flips |\n");
    printf("|---:|---:|---:|---:|---:|---:|\n");
    for (size_t j = 0; j < njobs; j++) {
        const row *r = &rows[j];
        if (jobs[j].kind != SET_UNIFORM || r->linf <= 0) continue;
        printf("| %.0e | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.4f | %.4f |\n",
               (double)nrun[j], r->walk[0], r->walk[1], r->orient[0], r->orient[1],
               r->tests[0], r->tests[1], r->shrinks[1], r->flips[1]);
    }

    /* the targets, against the rows at 1e6 (or the largest quick size) */
    size_t ref = quick ? 1 : 2;
    const row *u = &rows[ref];
    double best_rebuild = 0, worst_bytes = 0;
    const char *best_set = "";
    for (size_t j = 0; j < njobs; j++) {
        if (nrun[j] != nrun[ref]) continue;
        if (rows[j].rebuild > best_rebuild) best_rebuild = rows[j].rebuild, best_set = set_name[jobs[j].kind];
        if (rows[j].bytes > worst_bytes) worst_bytes = rows[j].bytes;
    }
    printf("\nTargets at N = %.0e: build >= %.0f M points/s: **%.2f** (%s); rebuild after "
           "small moves >= %.0f M points/s: **%.2f** on uniform points (%s), best **%.2f** "
           "(%s, %s); <= %.0f bytes/point: **%.1f** on uniform points, at most %.1f over "
           "all sets (%s); L-inf build time <= %.1fx the L2 one: **%.2fx** (%s).\n\n",
           (double)nrun[ref], TARGET_BUILD / 1e6, u->build / 1e6,
           u->build >= TARGET_BUILD ? "met" : "not met", TARGET_REBUILD / 1e6,
           u->rebuild / 1e6, u->rebuild >= TARGET_REBUILD ? "met" : "not met",
           best_rebuild / 1e6, best_set, best_rebuild >= TARGET_REBUILD ? "met" : "not met",
           TARGET_BYTES, u->bytes, worst_bytes,
           worst_bytes <= TARGET_BYTES ? "met" : "not met", TARGET_LINF,
           u->linf > 0 ? u->build / u->linf : 0.0,
           u->linf > 0 && u->build / u->linf <= TARGET_LINF ? "met" : "not met");
    const row *j1 = NULL, *j2 = NULL;
    for (size_t j = 0; j < njobs; j++) {
        if (jobs[j].kind == SET_JITTER) j1 = &rows[j];
        if (jobs[j].kind == SET_BOUNDARY) j2 = &rows[j];
    }
    const row *srt = NULL;
    for (size_t j = 0; j < njobs; j++)
        if (jobs[j].kind == SET_UNIFORM_SORTED) srt = &rows[j];
    printf("Reading: at N = %.0e cvt builds %.1fx as fast as qhull", (double)nrun[ref],
           u->qhull > 0 ? u->build / u->qhull : 0.0);
    if (srt)
        printf(", and %.0f%% faster when the caller's points are numbered in Hilbert "
               "order (fewer cache misses)", 100.0 * (srt->build / u->build - 1.0));
    printf(". ");
    if (j1 && j2) {
        printf("A rebuild is cheap only when the flip repair succeeds: it did in %d/%d "
               "rounds on uniform points (taking out and putting back %.0f vertices a "
               "round), %d/%d on the free jittered grid and %d/%d with the boundary on "
               "the square; a round in which a hull vertex, or too many vertices, would "
               "have to be taken out re-inserts every point",
               u->rep, u->rounds, u->reinserted, j1->rep, j1->rounds, j2->rep, j2->rounds);
        if (u->rep == 0 && u->build > 0)
            printf(" (on uniform points at %.2fx the speed of a build)", u->rebuild / u->build);
        printf(".\n\n");
    } else {
        printf("\n\n");
    }
    return fail;
}
