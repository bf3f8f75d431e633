/* cvt: the command-line program.  It parses arguments, calls the library,
 * prints, and chooses exit codes; it is the only file that exits.
 *
 * Exit codes: 0 success, 1 bad input (file or arguments), 2 a run that
 * failed (OpenCL, memory, internal error).
 */
#define _POSIX_C_SOURCE 200809L
#include "cvt_cells.h"
#include "cvt_clip.h"
#include "cvt_density.h"
#include "cvt_domain.h"
#include "cvt_dt.h"
#include "cvt_integrate.h"
#include "cvt_integrate_cl.h"
#include "cvt_io.h"
#include "cvt_lloyd.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define CVT_VERSION "0.1"

static const char *prog = "cvt";

static void die(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", prog);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(code);
}

static const char *USAGE =
    "usage: cvt COMMAND [OPTIONS]\n"
    "\n"
    "Commands:\n"
    "  run          centroidal Voronoi tessellation by Lloyd iteration (the main job)\n"
    "  triangulate  Delaunay triangulation of a point set\n"
    "  voronoi      Voronoi cells of a point set, clipped to a domain\n"
    "  info         OpenCL platforms and devices, and which one `auto` uses\n"
    "  help CMD     options of a command\n"
    "\n"
    "Run `cvt help run` for the main job's options.\n";

static const char *USAGE_TRIANGULATE =
    "usage: cvt triangulate [--norm l2|linf] [-o OUT] [--stats] [--check] [--linf-effort X] IN\n"
    "       cvt triangulate --random N [--seed S] [--norm l2|linf] [-o OUT] [--stats]\n"
    "\n"
    "IN: points as text, one \"x y\" a line ('#' comments), or a Triangle .node file.\n"
    "OUT by extension: .tri (three 0-based indices into IN a line, counter-clockwise),\n"
    ".msh (Gmsh 4.1), .vtk (legacy VTK), .svg (a picture).  Without -o nothing is\n"
    "written.  Duplicate points are merged into their first occurrence: they appear in\n"
    "no triangle, and the program says which input lines were merged into which.\n"
    "  --stats  counts, duplicates, predicate filter failures, time per phase\n"
    "  --check  verify the triangulation with exact predicates (slow): its structure, and\n"
    "           the empty circle across every edge (L2) or every square searched for points\n"
    "           inside (L-inf; a triangle on the hull that holds one is reported, not failed:\n"
    "           it may fill a pocket the L-inf Delaunay graph leaves there)\n"
    "  --linf-effort X  L-inf: the work bounds of the pass that settles sets full of shared\n"
    "           coordinates, times X (default 1).  When a bound stops it with work left the\n"
    "           program warns: a triangle's square may then hold a point (--check tells)\n";

static const char *USAGE_VORONOI =
    "usage: cvt voronoi [--norm l2|linf] [--domain D] [--cell-threads N] [-o OUT] [--stats] IN\n"
    "       cvt voronoi --random N [--seed S] ...\n"
    "\n"
    "Voronoi cells of the points of IN, clipped to the domain D:\n"
    "  unit-square (default), box:X0,Y0,X1,Y1, or a convex polygon FILE.poly\n"
    "OUT by extension: .cells (one line per point, in input order: \"i k x1 y1 ... xk yk\",\n"
    "the cell counter-clockwise), .svg (a picture), .vtk (polygons).\n"
    "Every point must lie in the domain; the first one outside is an error.\n"
    "--cell-threads N builds the cells on N threads (0: one a processor; default 1);\n"
    "the cells are the same for every N.\n";

static const char *USAGE_RUN =
    "usage: cvt run [OPTIONS]\n"
    "\n"
    "Lloyd iteration: triangulate, build the Voronoi cells clipped to the domain,\n"
    "integrate, move every generator to its cell's centroid; repeat.\n"
    "  --norm l2|linf          the norm of the Voronoi diagram (l2)\n"
    "  --domain D              unit-square (default), box:X0,Y0,X1,Y1, or FILE.poly (convex)\n"
    "  --size EXPR             a mesh-size field h(x,y); the density is h^-4\n"
    "  --density EXPR          a density rho(x,y) (default: uniform)\n"
    "                          EXPR is a C expression in x and y (sqrt, exp, sin, fabs,\n"
    "                          fmin, fmax, pow, ..., pi, e) or a built-in name:\n"
    "%s"
    "  --points N              number of generators; default: with --size, the\n"
    "                          integral of 1/h^2 over the domain; otherwise 1000\n"
    "  --init FILE             initial generators from a points file instead\n"
    "  --seed S                random seed of the initial generators (1)\n"
    "  --iters K               at most K iterations (100)\n"
    "  --tol T                 stop when the largest move / cell size is below T (0: off)\n"
    "  --quadrature D          triangle quadrature degree (5)\n"
    "  --centroids P           serial | opencl | auto (serial)\n"
    "  --threads N             OpenCL compute units (all)\n"
    "  --cell-threads N        threads building the Voronoi cells (1; 0: one a processor);\n"
    "                          the result is the same for every N\n"
    "  --cl-device D           OpenCL device: index or name part (env CVT_CL_DEVICE)\n"
    "  -o OUT                  .xy generators, .msh (Gmsh 4.1, nodes and triangles),\n"
    "                          .vtk mesh, .cells\n"
    "  --svg PIC               picture of the final cells, coloured by cell area\n"
    "                          relative to its target (h^2 at the generator, scaled)\n"
    "  --svg-initial PIC       picture of the initial cells\n"
    "  --log LOG.csv           one row per iteration: energy (and L-inf energy), move,\n"
    "                          seconds per phase\n"
    "  --quiet                 no progress line and no summary\n";

/* ---- argument helpers ---- */

static long parse_long(const char *opt, const char *s, long lo, long hi)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        die(1, "%s: expected an integer in [%ld, %ld], got '%s'", opt, lo, hi, s);
    return v;
}

static double parse_double(const char *opt, const char *s)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v)) die(1, "%s: expected a number, got '%s'", opt, s);
    return v;
}

static cvt_norm parse_norm(const char *s)
{
    if (!strcmp(s, "l2") || !strcmp(s, "L2")) return CVT_NORM_L2;
    if (!strcmp(s, "linf") || !strcmp(s, "Linf") || !strcmp(s, "inf")) return CVT_NORM_LINF;
    die(1, "--norm: expected l2 or linf, got '%s'", s);
    return CVT_NORM_L2;
}

static const char *ext(const char *path)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    return (dot && (!slash || dot > slash)) ? dot + 1 : "";
}

/* A reader's failure is bad input (exit 1), a missing file included; a
 * writer's is a failed run (exit 2), unless its arguments were bad. */
static void io_die_code(int code, const cvt_io_error *e)
{
    char buf[1024];
    cvt_io_error_format(e, buf, sizeof buf);
    die(code, "%s", buf);
}
static void read_die(const cvt_io_error *e) { io_die_code(1, e); }
static void io_die(cvt_status s, const cvt_io_error *e) { io_die_code(s == CVT_ERR_INPUT ? 1 : 2, e); }

static void load_domain(const char *spec, cvt_domain *dom)
{
    cvt_domain_init(dom, NULL);
    cvt_status s;
    if (!strcmp(spec, "unit-square")) {
        s = cvt_domain_box(dom, 0, 0, 1, 1);
    } else if (!strncmp(spec, "box:", 4)) {
        double v[4];
        const char *p = spec + 4;
        for (int k = 0; k < 4; k++) {
            char *end;
            v[k] = strtod(p, &end);
            if (end == p || (k < 3 && *end != ',') || (k == 3 && *end))
                die(1, "--domain: expected box:X0,Y0,X1,Y1, got '%s'", spec);
            p = end + 1;
        }
        s = cvt_domain_box(dom, v[0], v[1], v[2], v[3]);
        if (s != CVT_OK) die(1, "--domain: '%s' is not a box with X0 < X1 and Y0 < Y1", spec);
    } else if (!strcmp(ext(spec), "poly")) {
        cvt_io_error e;
        s = cvt_io_read_poly(spec, dom, &e);
        if (s != CVT_OK) read_die(&e);
    } else {
        die(1, "--domain: expected unit-square, box:X0,Y0,X1,Y1 or a .poly file, got '%s'", spec);
        return;
    }
    if (s != CVT_OK) die(1, "--domain: %s", cvt_status_str(s));
    if (!dom->convex)
        die(1, "%s: the domain is not convex; cells are clipped to convex domains for now", spec);
}

/* Line number of the k-th point of a points file (for messages): the k-th
 * line with data, after the header line of a .node file. */
static unsigned long point_line(const char *path, size_t k)
{
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    int node = !strcmp(ext(path), "node");
    char buf[4096];
    unsigned long line = 0;
    size_t seen = 0;
    int header = node;
    while (fgets(buf, sizeof buf, f)) {
        line++;
        char *p = buf;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == '#' || *p == '\n' || *p == '\r' || !*p) continue;
        if (header) {
            header = 0;
            continue;
        }
        if (seen++ == k) break;
    }
    fclose(f);
    return line;
}

static double *load_points(const char *path, size_t *n)
{
    double *xy;
    cvt_io_error e;
    cvt_status s = cvt_io_read_points(path, NULL, &xy, n, &e);
    if (s != CVT_OK) read_die(&e);
    return xy;
}

static double *random_points(size_t n, uint64_t seed, const cvt_domain *dom)
{
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    double *xy = malloc(2 * n * sizeof *xy);
    if (!xy) die(2, "out of memory");
    for (size_t i = 0; i < n; i++) {
        xy[2 * i] = dom->xmin + (dom->xmax - dom->xmin) * cvt_rng_uniform(&r);
        xy[2 * i + 1] = dom->ymin + (dom->ymax - dom->ymin) * cvt_rng_uniform(&r);
    }
    return xy;
}

static void report_duplicates(const cvt_dt *dt, const char *in, int verbose)
{
    size_t d = dt->stats.n_duplicates;
    if (!d) return;
    fprintf(stderr, "%s: merged %zu duplicate point%s into earlier ones\n", prog, d,
            d == 1 ? "" : "s");
    size_t shown = 0;
    for (size_t i = 0; i < dt->n_points && (verbose || shown < 5); i++) {
        if (dt->dup_of[i] == i) continue;
        if (in)
            fprintf(stderr, "  point %zu (line %lu) = point %u (line %lu)\n", i, point_line(in, i),
                    dt->dup_of[i], point_line(in, dt->dup_of[i]));
        else
            fprintf(stderr, "  point %zu = point %u\n", i, dt->dup_of[i]);
        shown++;
    }
    if (shown < d) fprintf(stderr, "  ... (--stats lists all)\n");
}

static void print_dt_stats(const cvt_dt *dt, double t_read)
{
    const cvt_dt_stats *s = &dt->stats;
    fprintf(stderr,
            "points %zu, duplicates %zu, triangles %zu, hull edges %zu\n"
            "walk steps %zu, cavity shrinks %zu\n"
            "orient2d %llu (exact %llu), incircle %llu (exact %llu, ties broken %llu), "
            "insquare %llu (ties %llu)\n"
            "time: read %.3f s, sort %.3f s, insert %.3f s\n%s",
            s->n_points, s->n_duplicates, s->n_tri, s->n_hull, s->walk_steps, s->cavity_shrinks,
            (unsigned long long)s->pred.orient, (unsigned long long)s->pred.orient_exact,
            (unsigned long long)s->pred.incircle, (unsigned long long)s->pred.incircle_exact,
            (unsigned long long)s->pred.incircle_sos, (unsigned long long)s->pred.insquare,
            (unsigned long long)s->pred.insquare_ties, t_read, s->t_sort, s->t_insert,
            dt->norm != CVT_NORM_LINF ? ""
            : s->linf_unsettled == 1 ? "settling: stopped on its work bound, work left\n"
            : s->linf_unsettled      ? "settling: done, but a triangle holding a point is left\n"
                                     : "settling: done, nothing left that it knows of\n");
}

static const char *dt_error(cvt_status s)
{
    switch (s) {
    case CVT_ERR_INPUT:
        return "need at least 3 points with finite coordinates, none of them (if nonzero) "
               "2^400 times smaller in magnitude than the largest";
    case CVT_ERR_DEGENERATE: return "all points are collinear (or coincide): no triangulation";
    default: return cvt_status_str(s);
    }
}

/* ---- common option parsing of triangulate / voronoi ---- */

typedef struct {
    cvt_norm norm;
    const char *out, *in, *domain;
    size_t random_n;
    uint64_t seed;
    int stats, check;
    int threads;   /* voronoi: threads building the cells */
    double effort; /* triangulate: cvt_dt.linf_effort */
} geo_opts;

static void parse_geo(int argc, char **argv, geo_opts *o, int voronoi, const char *usage)
{
    memset(o, 0, sizeof *o);
    o->seed = 1;
    o->threads = 1;
    o->domain = "unit-square";
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
#define NEXT() (i + 1 < argc ? argv[++i] : (die(1, "%s needs a value", a), ""))
        if (!strcmp(a, "--norm")) o->norm = parse_norm(NEXT());
        else if (!strcmp(a, "-o")) o->out = NEXT();
        else if (!strcmp(a, "--random")) o->random_n = (size_t)parse_long(a, NEXT(), 3, 100000000);
        else if (!strcmp(a, "--seed")) o->seed = (uint64_t)parse_long(a, NEXT(), 0, 0x7fffffffffffffffL);
        else if (!strcmp(a, "--stats")) o->stats = 1;
        else if (!strcmp(a, "--check")) o->check = 1;
        else if (!voronoi && !strcmp(a, "--linf-effort")) {
            o->effort = parse_double(a, NEXT());
            if (!(o->effort > 0 && o->effort <= 1e6))
                die(1, "--linf-effort %s: give a number in (0, 1e6]", argv[i]);
        } else if (voronoi && !strcmp(a, "--domain")) o->domain = NEXT();
        else if (voronoi && !strcmp(a, "--cell-threads"))
            o->threads = (int)parse_long(a, NEXT(), 0, CVT_POOL_MAX);
        else if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(usage, stdout);
            exit(0);
        } else if (a[0] == '-' && a[1]) die(1, "unknown option '%s' (see cvt help %s)", a, argv[1]);
        else if (o->in) die(1, "one input file only ('%s' and '%s')", o->in, a);
        else o->in = a;
#undef NEXT
    }
    if (!o->in && !o->random_n) die(1, "no input: give a points file or --random N\n%s", usage);
    if (o->in && o->random_n) die(1, "give a points file or --random N, not both");
}

static int cmd_triangulate(int argc, char **argv)
{
    geo_opts o;
    parse_geo(argc, argv, &o, 0, USAGE_TRIANGULATE);
    const char *fmt = o.out ? ext(o.out) : "";
    if (o.out && strcmp(fmt, "tri") && strcmp(fmt, "msh") && strcmp(fmt, "vtk") && strcmp(fmt, "svg"))
        die(1, "-o %s: unknown output format '.%s' (use .tri, .msh, .vtk or .svg)", o.out, fmt);
    double t0 = cvt_now();
    size_t n;
    cvt_domain unit;
    cvt_domain_init(&unit, NULL);
    cvt_domain_box(&unit, 0, 0, 1, 1);
    double *xy = o.in ? load_points(o.in, &n) : random_points(n = o.random_n, o.seed, &unit);
    double t_read = cvt_now() - t0;
    cvt_dt dt;
    cvt_dt_init(&dt, o.norm, NULL);
    dt.linf_effort = o.effort;
    cvt_status s = cvt_dt_build(&dt, xy, n);
    if (s != CVT_OK) die(s == CVT_ERR_INPUT || s == CVT_ERR_DEGENERATE ? 1 : 2, "%s: %s",
                         o.in ? o.in : "random points", dt_error(s));
    if (dt.stats.linf_unsettled == 1)
        fprintf(stderr,
                "%s: warning: the L-inf settling pass stopped on its work bound with work left:\n"
                "  some triangle's square may hold a point (--check finds them; --linf-effort X\n"
                "  with X > %g works harder)\n",
                prog, o.effort > 0 ? o.effort : 1.0);
    else if (dt.stats.linf_unsettled)
        fprintf(stderr,
                "%s: warning: the L-inf settling pass left a triangle whose square holds a point\n"
                "  and that it could not fix (--check finds them all)\n", prog);
    if (o.check) {
        char why[512];
        if (cvt_dt_check(&dt, why, sizeof why) != CVT_OK) die(2, "check failed: %s", why);
        if (o.norm == CVT_NORM_LINF) {
            size_t held, on_hull;
            s = cvt_dt_check_squares(&dt, &held, &on_hull, why, sizeof why);
            if (s != CVT_OK) die(2, "check: %s", cvt_status_str(s));
            if (held > on_hull)
                die(2, "check failed: %zu triangles' squares hold a point (%zu of them on the hull); %s",
                    held, on_hull, why);
            if (held)
                fprintf(stderr, "check: ok but for %zu triangles touching the hull whose squares "
                        "hold a point (%s); such a triangle can be unavoidable: it may fill a "
                        "pocket that no L-inf Delaunay triangle covers\n", held, why);
            else
                fprintf(stderr, "check: ok (every square is empty)\n");
        } else {
            fprintf(stderr, "check: ok\n");
        }
    }
    report_duplicates(&dt, o.in, o.stats);
    if (o.stats) print_dt_stats(&dt, t_read);
    if (o.out) {
        cvt_io_error e;
        if (!strcmp(fmt, "tri")) s = cvt_io_write_tri(o.out, n, dt.n_tri, dt.tri_v, &e);
        else if (!strcmp(fmt, "msh")) s = cvt_io_write_msh(o.out, n, xy, dt.n_tri, dt.tri_v, 0, NULL, &e);
        else if (!strcmp(fmt, "vtk"))
            s = cvt_io_write_vtk(o.out, n, xy, dt.n_tri, dt.tri_v, 0, NULL, NULL, NULL, &e);
        else {
            cvt_io_svg pic;
            memset(&pic, 0, sizeof pic);
            pic.n_points = n, pic.xy = xy, pic.n_tri = dt.n_tri, pic.tri_v = dt.tri_v;
            s = cvt_io_write_svg(o.out, &pic, &e);
        }
        if (s != CVT_OK) io_die(s, &e);
        fprintf(stderr, "%s: %zu triangles written to %s\n", prog, dt.n_tri, o.out);
    } else if (!o.stats) {
        fprintf(stderr, "%s: %zu points, %zu triangles (no -o: nothing written)\n", prog, n, dt.n_tri);
    }
    cvt_dt_free(&dt);
    cvt_domain_free(&unit);
    free(xy);
    return 0;
}

/* Checks that every point lies in the domain, naming the first one outside. */
static void check_inside(const double *xy, size_t n, const cvt_domain *dom, const char *in,
                         const char *dspec)
{
    for (size_t i = 0; i < n; i++) {
        if (cvt_domain_contains(dom, xy + 2 * i)) continue;
        if (in)
            die(1, "%s:%lu: point (%.17g, %.17g) is outside the domain %s", in, point_line(in, i),
                xy[2 * i], xy[2 * i + 1], dspec);
        die(1, "point %zu (%.17g, %.17g) is outside the domain %s", i, xy[2 * i], xy[2 * i + 1], dspec);
    }
}

/* Colour value of each cell: its area relative to its target, on a log
 * scale.  The target area is h(x_i)^2 (the size field at the generator)
 * scaled so that the targets add up to the domain's area; 0.5 is on
 * target, 0 and 1 a factor 4 below and above. */
static double *area_values(const cvt_cells *c, const double *xy, size_t n,
                           const cvt_density *rho, double domain_area)
{
    double *v = malloc((n + 1) * sizeof *v), *h = malloc((n + 1) * sizeof *h);
    double *px = malloc((n + 1) * sizeof *px), *py = malloc((n + 1) * sizeof *py);
    if (!v || !h || !px || !py) die(2, "out of memory drawing %zu cells", n);
    for (size_t i = 0; i < n; i++) px[i] = xy[2 * i], py[i] = xy[2 * i + 1];
    for (size_t i = 0; i < n; i += CVT_DENSITY_BLOCK) {
        size_t m = n - i < CVT_DENSITY_BLOCK ? n - i : CVT_DENSITY_BLOCK;
        if (rho) cvt_density_eval_h(rho, m, px + i, py + i, h + i);
        else for (size_t q = 0; q < m; q++) h[i + q] = 1;
    }
    double sum = 0;
    for (size_t i = 0; i < n; i++) if (c->start[i + 1] > c->start[i]) sum += h[i] * h[i];
    for (size_t i = 0; i < n; i++) {
        size_t k0 = c->start[i];
        double a = cvt_clip_area(c->vx + k0, c->vy + k0, c->start[i + 1] - k0);
        double target = h[i] * h[i] * domain_area / sum;
        double r = a > 0 && target > 0 ? log2(a / target) : -2;
        double col = 0.5 + 0.25 * r;
        v[i] = col < 0 ? 0 : col > 1 ? 1 : col;
    }
    free(h), free(px), free(py);
    return v;
}

static void write_cells_svg(const char *path, size_t n, const double *xy, const cvt_cells *c,
                            const cvt_domain *dom, const double *values)
{
    cvt_io_svg pic;
    memset(&pic, 0, sizeof pic);
    pic.n_points = n, pic.xy = xy;
    pic.n_cells = n, pic.cell_start = c->start, pic.cell_vx = c->vx, pic.cell_vy = c->vy;
    pic.cell_value = values;
    pic.domain = dom;
    cvt_io_error e;
    cvt_status s = cvt_io_write_svg(path, &pic, &e);
    if (s != CVT_OK) io_die(s, &e);
}

static int cmd_voronoi(int argc, char **argv)
{
    geo_opts o;
    parse_geo(argc, argv, &o, 1, USAGE_VORONOI);
    const char *fmt = o.out ? ext(o.out) : "";
    if (o.out && strcmp(fmt, "cells") && strcmp(fmt, "vtk") && strcmp(fmt, "svg"))
        die(1, "-o %s: unknown output format '.%s' (use .cells, .vtk or .svg)", o.out, fmt);
    cvt_domain dom;
    load_domain(o.domain, &dom);
    size_t n;
    double *xy = o.in ? load_points(o.in, &n) : random_points(n = o.random_n, o.seed, &dom);
    if (!o.in) {
        /* random points of a non-box domain: keep those inside */
        size_t k = 0;
        for (size_t i = 0; i < n; i++)
            if (cvt_domain_contains(&dom, xy + 2 * i)) xy[2 * k] = xy[2 * i], xy[2 * k + 1] = xy[2 * i + 1], k++;
        n = k;
    }
    check_inside(xy, n, &dom, o.in, o.domain);
    cvt_dt dt;
    cvt_dt_init(&dt, o.norm, NULL);
    cvt_status s = cvt_dt_build(&dt, xy, n);
    if (s != CVT_OK) die(s == CVT_ERR_INPUT || s == CVT_ERR_DEGENERATE ? 1 : 2, "%s: %s",
                         o.in ? o.in : "random points", dt_error(s));
    report_duplicates(&dt, o.in, o.stats);
    cvt_cells c;
    cvt_cells_init(&c, NULL);
    s = cvt_cells_set_threads(&c, o.threads);
    if (s != CVT_OK) die(2, "--cell-threads %d: %s", o.threads, cvt_status_str(s));
    double t0 = cvt_now();
    s = cvt_cells_build(&dt, &dom, &c);
    if (s != CVT_OK) die(2, "Voronoi cells: %s %s", cvt_status_str(s), cvt_last_internal_error());
    double t_cells = cvt_now() - t0;
    if (o.stats) {
        print_dt_stats(&dt, 0);
        fprintf(stderr, "cells: %zu vertices, %zu clipped, %.3f s\n", (size_t)c.start[n], c.n_clipped,
                t_cells);
    }
    if (o.out) {
        cvt_io_error e;
        if (!strcmp(fmt, "cells")) s = cvt_io_write_cells(o.out, n, c.start, c.vx, c.vy, &e);
        else if (!strcmp(fmt, "vtk")) s = cvt_io_write_vtk_cells(o.out, n, c.start, c.vx, c.vy, NULL, NULL, &e);
        else {
            double *val = area_values(&c, xy, n, NULL, dom.area);
            write_cells_svg(o.out, n, xy, &c, &dom, val);
            free(val);
            s = CVT_OK;
        }
        if (s != CVT_OK) io_die(s, &e);
        fprintf(stderr, "%s: %zu cells written to %s\n", prog, n, o.out);
    }
    cvt_cells_free(&c);
    cvt_dt_free(&dt);
    cvt_domain_free(&dom);
    free(xy);
    return 0;
}

/* ---- run ---- */

typedef struct {
    int quiet, tty, iters;
    double t_start, last_print;
    FILE *log;
    const char *log_path;
    double first_energy;
    double sum_t[4];
    double last_energy, last_move;
    int last_iter;
} run_state;

static int on_progress(void *ctx, const cvt_iter_info *it)
{
    run_state *r = ctx;
    double now = cvt_now();
    double per = it->t_triangulate + it->t_cells + it->t_centroids + it->t_move;
    r->sum_t[0] += it->t_triangulate, r->sum_t[1] += it->t_cells;
    r->sum_t[2] += it->t_centroids, r->sum_t[3] += it->t_move;
    r->last_energy = it->energy, r->last_move = it->max_move, r->last_iter = it->iter;
    if (it->iter == 1) r->first_energy = it->energy;
    if (r->log) {
        char einf[40] = ""; /* empty in L2 runs */
        if (!isnan(it->energy_inf)) snprintf(einf, sizeof einf, "%.17g", it->energy_inf);
        fprintf(r->log, "%d,%.17g,%s,%.6g,%.6f,%.6f,%.6f,%.6f,%d\n", it->iter, it->energy,
                einf, it->max_move, it->t_triangulate, it->t_cells, it->t_centroids,
                it->t_move, it->repaired);
    }
    if (!r->quiet && (r->tty || now - r->last_print >= 1.0 || it->iter == r->iters)) {
        double elapsed = now - r->t_start;
        double left = elapsed / it->iter * (r->iters - it->iter);
        fprintf(stderr, "%siter %d/%d  energy %.9g  max move %.3g  %.3f s/iter  ~%.0f s left%s",
                r->tty ? "\r" : "", it->iter, r->iters, it->energy, it->max_move, per, left,
                r->tty ? "\033[K" : "\n");
        r->last_print = now;
    }
    return 0;
}

static void lib_log(void *ctx, const char *msg)
{
    (void)ctx;
    fprintf(stderr, "%s: %s\n", prog, msg);
}

/* Writes the result.  Generators and cells (.xy, .cells) come in the order
 * of the initial generators (an --init file's order); meshes (.msh, .vtk)
 * number their nodes as the engine does, along a Hilbert curve, which keeps
 * neighbours close for the solvers that read them. */
static void write_run_output(const char *out, size_t n, const double *xy, const cvt_idx *input,
                             const cvt_dt *dt, const cvt_cells *c)
{
    const char *fmt = ext(out);
    cvt_io_error e;
    cvt_status s;
    if ((!strcmp(fmt, "msh") || !strcmp(fmt, "vtk")) && dt->stats.linf_unsettled)
        fprintf(stderr, "%s: warning: the L-inf settling pass %s: some triangle's square in %s "
                "may hold a point\n", prog,
                dt->stats.linf_unsettled == 1 ? "stopped on its work bound"
                                              : "left a triangle it could not fix", out);
    if (!strcmp(fmt, "msh")) {
        s = cvt_io_write_msh(out, n, xy, dt->n_tri, dt->tri_v, 0, NULL, &e);
    } else if (!strcmp(fmt, "vtk")) {
        s = cvt_io_write_vtk(out, n, xy, dt->n_tri, dt->tri_v, 0, NULL, NULL, NULL, &e);
    } else if (!strcmp(fmt, "xy")) {
        double *o = malloc(2 * n * sizeof *o);
        if (!o) die(2, "out of memory");
        for (size_t k = 0; k < n; k++) o[2 * input[k]] = xy[2 * k], o[2 * input[k] + 1] = xy[2 * k + 1];
        s = cvt_io_write_xy(out, n, o, &e);
        free(o);
    } else {
        size_t nv = c->start[n];
        cvt_idx *st = malloc((n + 1) * sizeof *st), *at = malloc((n + 1) * sizeof *at);
        double *vx = malloc((nv + 1) * sizeof *vx), *vy = malloc((nv + 1) * sizeof *vy);
        if (!st || !at || !vx || !vy) die(2, "out of memory");
        for (size_t k = 0; k < n; k++) at[input[k]] = (cvt_idx)k;
        st[0] = 0;
        for (size_t i = 0; i < n; i++) {
            cvt_idx k = at[i], k0 = c->start[k], m = c->start[k + 1] - k0;
            memcpy(vx + st[i], c->vx + k0, m * sizeof *vx);
            memcpy(vy + st[i], c->vy + k0, m * sizeof *vy);
            st[i + 1] = st[i] + m;
        }
        s = cvt_io_write_cells(out, n, st, vx, vy, &e);
        free(st), free(at), free(vx), free(vy);
    }
    if (s != CVT_OK) io_die(s, &e);
}

/* The constant value of a uniform density (the energy scales with it). */
static double rho_scale(const cvt_density *rho)
{
    double x = 0.5, y = 0.5, r = 1;
    cvt_density_eval(rho, 1, &x, &y, &r);
    return r > 0 ? r : 1;
}

static int inside_domain(const void *ctx, const double *p)
{
    return cvt_domain_contains(ctx, p);
}

static int cmd_run(int argc, char **argv)
{
    cvt_params p = cvt_params_default();
    const char *domain = "unit-square", *size = NULL, *density = NULL, *init = NULL;
    const char *out = NULL, *svg = NULL, *svg0 = NULL, *logp = NULL;
    long points = 0;
    uint64_t seed = 1;
    int quiet = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
#define NEXT() (i + 1 < argc ? argv[++i] : (die(1, "%s needs a value", a), ""))
        if (!strcmp(a, "--norm")) p.norm = parse_norm(NEXT());
        else if (!strcmp(a, "--domain")) domain = NEXT();
        else if (!strcmp(a, "--size")) size = NEXT();
        else if (!strcmp(a, "--density")) density = NEXT();
        else if (!strcmp(a, "--points")) points = parse_long(a, NEXT(), 3, 100000000);
        else if (!strcmp(a, "--init")) init = NEXT();
        else if (!strcmp(a, "--seed")) seed = (uint64_t)parse_long(a, NEXT(), 0, 0x7fffffffffffffffL);
        else if (!strcmp(a, "--iters")) p.iters = (int)parse_long(a, NEXT(), 1, 100000000);
        else if (!strcmp(a, "--tol")) {
            p.tol = parse_double(a, NEXT());
            if (p.tol < 0) die(1, "--tol: must be >= 0");
        } else if (!strcmp(a, "--quadrature")) p.degree = (int)parse_long(a, NEXT(), 1, 100);
        else if (!strcmp(a, "--centroids")) {
            const char *v = NEXT();
            if (!strcmp(v, "serial")) p.centroids = CVT_CENTROIDS_SERIAL;
            else if (!strcmp(v, "opencl")) p.centroids = CVT_CENTROIDS_OPENCL;
            else if (!strcmp(v, "auto")) p.centroids = CVT_CENTROIDS_AUTO;
            else die(1, "--centroids: expected serial, opencl or auto, got '%s'", v);
        } else if (!strcmp(a, "--threads")) p.threads = (int)parse_long(a, NEXT(), 1, 4096);
        else if (!strcmp(a, "--cell-threads")) p.cell_threads = (int)parse_long(a, NEXT(), 0, CVT_POOL_MAX);
        else if (!strcmp(a, "--cl-device")) p.cl_device = NEXT();
        else if (!strcmp(a, "-o")) out = NEXT();
        else if (!strcmp(a, "--svg")) svg = NEXT();
        else if (!strcmp(a, "--svg-initial")) svg0 = NEXT();
        else if (!strcmp(a, "--log")) logp = NEXT();
        else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) quiet = 1;
        else if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            char names[1024] = "";
            const char *const *nm = cvt_density_names();
            for (size_t k = 0; nm[k]; k += 2) {
                size_t l = strlen(names);
                snprintf(names + l, sizeof names - l, "                            %-8s %s\n", nm[k], nm[k + 1]);
            }
            printf(USAGE_RUN, names);
            exit(0);
        } else die(1, "unknown argument '%s' (see cvt help run)", a);
#undef NEXT
    }
    /* the iteration count is checked here too: --iters 0 is rejected above */
    if (size && density) die(1, "give --size or --density, not both");
    if (out) {
        const char *f = ext(out);
        if (strcmp(f, "xy") && strcmp(f, "msh") && strcmp(f, "vtk") && strcmp(f, "cells"))
            die(1, "-o %s: unknown output format '.%s' (use .xy, .msh, .vtk or .cells)", out, f);
    }
    if (svg && strcmp(ext(svg), "svg")) die(1, "--svg %s: the picture must be a .svg file", svg);
    if (svg0 && strcmp(ext(svg0), "svg")) die(1, "--svg-initial %s: the picture must be a .svg file", svg0);
    cvt_domain dom;
    load_domain(domain, &dom);

    cvt_density *rho;
    cvt_density_error de;
    const char *expr = size ? size : density ? density : "uniform";
    cvt_status s = cvt_density_new(expr, size ? CVT_FIELD_SIZE : CVT_FIELD_DENSITY, NULL, &rho, &de);
    if (s != CVT_OK) {
        fprintf(stderr, "%s: %s: column %d: %s\n", prog, size ? "--size" : "--density", de.column,
                de.message);
        fprintf(stderr, "  %s\n  %*s^\n", expr, de.column > 0 ? de.column - 1 : 0, "");
        exit(1);
    }
    s = cvt_density_validate(rho, dom.xmin, dom.ymin, dom.xmax, dom.ymax, inside_domain, &dom, &de);
    if (s != CVT_OK) die(1, "%s '%s': %s", size ? "--size" : "--density", expr, de.message);

    size_t n;
    double *xy;
    if (init) {
        xy = load_points(init, &n);
        for (size_t i = 0; i < n; i++)
            if (!cvt_domain_contains(&dom, xy + 2 * i))
                die(1, "%s:%lu: point (%.17g, %.17g) is outside the domain %s", init, point_line(init, i),
                    xy[2 * i], xy[2 * i + 1], domain);
    } else {
        n = points ? (size_t)points : size ? cvt_lloyd_count_from_size(&dom, rho) : 1000;
        s = cvt_lloyd_sample(&dom, rho, n, seed, NULL, &xy);
        if (s != CVT_OK) die(2, "could not sample %zu initial points: %s", n, cvt_status_str(s));
    }

    run_state rs;
    memset(&rs, 0, sizeof rs);
    rs.quiet = quiet;
    rs.tty = isatty(2);
    rs.iters = p.iters;
    if (logp) {
        /* the log is written as the run goes, to a temporary name renamed
         * at the end, so an interrupted run leaves no half log behind */
        static char tmp[4096];
        snprintf(tmp, sizeof tmp, "%s.part", logp);
        rs.log = fopen(tmp, "w");
        if (!rs.log) die(1, "--log %s: %s", logp, strerror(errno));
        rs.log_path = tmp;
        fprintf(rs.log, "iteration,energy,energy_inf,max_move,t_triangulate,t_cells,t_centroids,t_move,repaired\n");
    }
    p.progress = on_progress;
    p.progress_ctx = &rs;
    p.energy_inf = logp != NULL; /* the log's energy_inf column */
    p.log = lib_log;
    cvt_lloyd *L;
    char why[4096];
    s = cvt_lloyd_new(&p, &dom, rho, xy, n, &L, why, sizeof why);
    if (s != CVT_OK) {
        if (rs.log) fclose(rs.log), remove(rs.log_path);
        die(s == CVT_ERR_INPUT ? 1 : 2, "%s", why);
    }
    if (svg0) {
        if (cvt_lloyd_finish(L) != CVT_OK) die(2, "%s", cvt_lloyd_error(L));
        const cvt_cells *c = cvt_lloyd_cells(L);
        double *val = area_values(c, xy, n, rho, dom.area);
        write_cells_svg(svg0, n, xy, c, &dom, val);
        free(val);
    }
    rs.t_start = cvt_now();
    int done = 0;
    s = cvt_lloyd_run(L, &done);
    if (rs.tty && !quiet) fputc('\n', stderr);
    if (s != CVT_OK) {
        if (rs.log) fclose(rs.log), remove(rs.log_path);
        die(s == CVT_ERR_INPUT ? 1 : 2, "iteration %d: %s", done + 1, cvt_lloyd_error(L));
    }
    if (rs.log) {
        if (fclose(rs.log) != 0 || rename(rs.log_path, logp) != 0)
            die(2, "--log %s: %s", logp, strerror(errno));
    }
    const double *fxy = cvt_lloyd_points(L, NULL);
    const cvt_cells *c = cvt_lloyd_cells(L);
    const cvt_dt *dt = cvt_lloyd_dt(L);
    if (out) write_run_output(out, n, fxy, cvt_lloyd_input_index(L), dt, c);
    if (svg) {
        double *val = area_values(c, fxy, n, rho, dom.area);
        write_cells_svg(svg, n, fxy, c, &dom, val);
        free(val);
    }
    if (!quiet) {
        double area = dom.area;
        double total = rs.sum_t[0] + rs.sum_t[1] + rs.sum_t[2] + rs.sum_t[3];
        fprintf(stderr, "%s: %zu points, %d iterations, %s norm, centroids: %s\n"
                "  energy %.9g (first %.9g)\n",
                prog, n, done, p.norm == CVT_NORM_L2 ? "L2" : "Linf", cvt_lloyd_backend(L),
                rs.last_energy, rs.first_energy);
        if (p.norm == CVT_NORM_LINF) {
            double e2, einf;
            if (cvt_lloyd_energy(L, &e2, &einf) != CVT_OK) die(2, "%s", cvt_lloyd_error(L));
            fprintf(stderr, "  final generators: energy %.9g, L-inf energy %.9g\n", e2, einf);
        }
        if (cvt_density_is_uniform(rho))
            fprintf(stderr, "  E*N/|Omega|^2 = %.6f (hexagonal limit 2G = 0.160375)\n",
                    rs.last_energy * (double)n / (area * area) / rho_scale(rho));
        fprintf(stderr, "  last max move %.3g of the cell size\n"
                "  time %.2f s (%.4f s/iteration): triangulate %.2f, cells %.2f, centroids %.2f, "
                "move %.2f\n",
                rs.last_move, total, done ? total / done : 0.0, rs.sum_t[0], rs.sum_t[1],
                rs.sum_t[2], rs.sum_t[3]);
        if (out) fprintf(stderr, "  wrote %s\n", out);
        if (svg) fprintf(stderr, "  wrote %s\n", svg);
        if (svg0) fprintf(stderr, "  wrote %s\n", svg0);
        if (logp) fprintf(stderr, "  wrote %s\n", logp);
    }
    cvt_lloyd_delete(L);
    cvt_density_delete(rho);
    cvt_domain_free(&dom);
    free(xy);
    return 0;
}

static int cmd_info(void)
{
    char why[1024];
    cvt_cl_env_prepare(0, why, sizeof why);
    static char buf[65536];
    cvt_status s;
    cvt_cl_info(buf, sizeof buf, &s);
    fputs(buf, stdout);
    if (s != CVT_OK) return 2;
    /* which device --centroids auto (and opencl) would take: open it */
    cvt_density *rho;
    cvt_density_error de;
    if (cvt_density_new("uniform", CVT_FIELD_DENSITY, NULL, &rho, &de) != CVT_OK) return 2;
    cvt_cl_options o = cvt_cl_options_default();
    o.rho = rho;
    cvt_cl_ctx *ctx;
    s = cvt_cl_new(&o, &ctx, why, sizeof why);
    if (s == CVT_OK) {
        printf("auto uses: %s%s\n", cvt_cl_device_name(ctx),
               getenv("CVT_CL_DEVICE") ? " (from CVT_CL_DEVICE)" : "");
        cvt_cl_delete(ctx);
    } else {
        printf("auto uses: the serial path (%s)\n", why);
    }
    cvt_density_delete(rho);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(USAGE, stderr);
        return 1;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "run")) return cmd_run(argc, argv);
    if (!strcmp(cmd, "triangulate")) return cmd_triangulate(argc, argv);
    if (!strcmp(cmd, "voronoi")) return cmd_voronoi(argc, argv);
    if (!strcmp(cmd, "info")) return cmd_info();
    if (!strcmp(cmd, "--version")) {
        printf("cvt %s\n", CVT_VERSION);
        return 0;
    }
    if (!strcmp(cmd, "help") || !strcmp(cmd, "-h") || !strcmp(cmd, "--help")) {
        const char *c = argc > 2 ? argv[2] : "";
        if (!strcmp(c, "triangulate")) fputs(USAGE_TRIANGULATE, stdout);
        else if (!strcmp(c, "voronoi")) fputs(USAGE_VORONOI, stdout);
        else if (!strcmp(c, "run")) {
            char *args[] = {argv[0], "run", "--help", NULL};
            return cmd_run(3, args);
        } else fputs(USAGE, stdout);
        return 0;
    }
    fprintf(stderr, "%s: unknown command '%s'\n%s", prog, cmd, USAGE);
    return 1;
}
