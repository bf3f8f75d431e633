/* cvt_lloyd: Lloyd iteration.  See cvt_lloyd.h.
 *
 * One step, for generators x_i:
 *   triangulate  cvt_dt_rebuild (flips when the moves were small)
 *   cells        cvt_cells_build, clipped to the domain
 *   centroids    mass m_i, moments, energy per cell (serial or OpenCL)
 *   move         x_i <- (mx_i, my_i) / m_i; the largest move relative to
 *                the cell's size sqrt(|V_i|) is the convergence measure.
 * The energy reported is that of the generators before the move; Lloyd's
 * step never increases it (up to quadrature error).
 */
#include "cvt_lloyd.h"

#include "cvt_clip.h"
#include "cvt_integrate_cl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

struct cvt_lloyd {
    cvt_params p;
    const cvt_domain *dom;
    const cvt_density *rho;
    size_t n;
    double *xy;      /* generators, renumbered along a Hilbert curve */
    cvt_idx *perm;   /* perm[k]: the caller's index of generator k */
    cvt_dt dt;
    cvt_cells cells;
    cvt_moments mom;
    cvt_cl_ctx *cl;
    int iter;
    int have_dt;
    int cells_current; /* dt and cells are those of xy (finish since the last step) */
    char backend[256];
    char err[512];
};

cvt_params cvt_params_default(void)
{
    cvt_params p;
    memset(&p, 0, sizeof p);
    p.norm = CVT_NORM_L2;
    p.iters = 100;
    p.tol = 0.0;
    p.degree = 5;
    p.centroids = CVT_CENTROIDS_SERIAL;
    p.cell_threads = 1;
    return p;
}

static void note(const cvt_lloyd *L, const char *msg)
{
    if (L->p.log) L->p.log(L->p.log_ctx, msg);
}

cvt_status cvt_lloyd_new(const cvt_params *p, const cvt_domain *dom,
                         const cvt_density *rho, const double *xy, size_t n,
                         cvt_lloyd **out, char *why, size_t why_len)
{
    *out = NULL;
    if (why && why_len) why[0] = 0;
#define BAD(...)                                                               \
    do {                                                                       \
        if (why && why_len) snprintf(why, why_len, __VA_ARGS__);               \
        return CVT_ERR_INPUT;                                                  \
    } while (0)
    if (n < 3) BAD("need at least 3 generators, got %zu", n);
    if (p->iters < 1) BAD("the iteration count must be at least 1, got %d", p->iters);
    if (!(p->tol >= 0)) BAD("the tolerance must be >= 0");
    const double *bary, *w;
    size_t nq;
    if (cvt_quadrature_rule(p->degree, &nq, &bary, &w) != CVT_OK)
        BAD("no quadrature rule of degree %d", p->degree);
    if (!dom->convex) BAD("the domain must be convex (holes come with conforming meshes)");
    if (p->cell_threads < 0 || p->cell_threads > CVT_POOL_MAX)
        BAD("the cells' thread count must be in [0, %d], got %d", (int)CVT_POOL_MAX, p->cell_threads);
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(xy[2 * i]) || !isfinite(xy[2 * i + 1]))
            BAD("generator %zu is not finite", i + 1);
        if (!cvt_domain_contains(dom, xy + 2 * i))
            BAD("generator %zu (%.17g, %.17g) is outside the domain", i + 1, xy[2 * i],
                xy[2 * i + 1]);
    }
#undef BAD
    cvt_lloyd *L = cvt_alloc(p->alloc, sizeof *L);
    if (!L) return CVT_ERR_NOMEM;
    memset(L, 0, sizeof *L);
    L->p = *p;
    L->dom = dom;
    L->rho = rho;
    L->n = n;
    cvt_dt_init(&L->dt, p->norm, p->alloc);
    cvt_cells_init(&L->cells, p->alloc);
    cvt_moments_init(&L->mom, p->alloc);
    L->xy = cvt_alloc(p->alloc, 2 * n * sizeof *L->xy);
    L->perm = cvt_alloc(p->alloc, n * sizeof *L->perm);
    cvt_status s = L->xy && L->perm ? cvt_moments_reserve(&L->mom, n) : CVT_ERR_NOMEM;
    if (s == CVT_OK) s = cvt_cells_set_threads(&L->cells, p->cell_threads);
    /* Renumber the generators along the triangulation's Hilbert order once:
     * every later phase then walks memory in spatial order (cells and
     * centroids run ~4x faster at 1e6 points than on randomly numbered
     * input).  The caller's numbering is kept in perm. */
    if (s == CVT_OK) s = cvt_dt_build(&L->dt, xy, n);
    if (s != CVT_OK) {
        if (why && why_len && s != CVT_ERR_NOMEM)
            snprintf(why, why_len, "the generators cannot be triangulated: %s",
                     s == CVT_ERR_DEGENERATE ? "they are all collinear" : cvt_status_str(s));
        cvt_lloyd_delete(L);
        return s == CVT_ERR_DEGENERATE ? CVT_ERR_INPUT : s;
    }
    for (size_t k = 0; k < n; k++) {
        cvt_idx i = L->dt.order[k];
        L->perm[k] = i;
        L->xy[2 * k] = xy[2 * (size_t)i];
        L->xy[2 * k + 1] = xy[2 * (size_t)i + 1];
    }
    snprintf(L->backend, sizeof L->backend, "serial");
    if (p->centroids != CVT_CENTROIDS_SERIAL) {
        char cause[2048] = "";
        cvt_cl_options o = cvt_cl_options_default();
        o.device = p->cl_device;
        o.n_units = p->threads;
        o.rho = rho;
        o.degree = p->degree;
        o.alloc = p->alloc;
        /* compute units by device fission (o.n_units); the PoCL cache
         * directory is settled by cvt_cl_new.  No process-wide thread limit
         * is set here: it would bind every later context of the process */
        s = cvt_cl_new(&o, &L->cl, cause, sizeof cause);
        if (s == CVT_OK) {
            snprintf(L->backend, sizeof L->backend, "OpenCL: %s", cvt_cl_device_name(L->cl));
        } else if (p->centroids == CVT_CENTROIDS_AUTO && s == CVT_ERR_CL) {
            char msg[2300];
            snprintf(msg, sizeof msg, "no usable OpenCL device (%s); using the serial "
                     "centroid path", cause);
            note(L, msg);
        } else {
            if (why && why_len) snprintf(why, why_len, "%s", cause);
            cvt_lloyd_delete(L);
            return s;
        }
    }
    *out = L;
    return CVT_OK;
}

void cvt_lloyd_delete(cvt_lloyd *L)
{
    if (!L) return;
    if (L->cl) cvt_cl_delete(L->cl);
    cvt_moments_free(&L->mom);
    cvt_cells_free(&L->cells);
    cvt_dt_free(&L->dt);
    cvt_free(L->p.alloc, L->xy);
    cvt_free(L->p.alloc, L->perm);
    cvt_free(L->p.alloc, L);
}

static cvt_status triangulate(cvt_lloyd *L)
{
    cvt_status s = L->have_dt ? cvt_dt_rebuild(&L->dt, L->xy)
                              : cvt_dt_build(&L->dt, L->xy, L->n);
    if (s != CVT_OK) {
        snprintf(L->err, sizeof L->err, "triangulation failed: %s%s%s", cvt_status_str(s),
                 s == CVT_ERR_INTERNAL ? " at " : "",
                 s == CVT_ERR_INTERNAL ? cvt_last_internal_error() : "");
        L->have_dt = 0;
        return s;
    }
    L->have_dt = 1;
    return CVT_OK;
}

static cvt_status cells(cvt_lloyd *L)
{
    cvt_status s = cvt_cells_build(&L->dt, L->dom, &L->cells);
    if (s != CVT_OK)
        snprintf(L->err, sizeof L->err, "Voronoi cells failed: %s%s%s", cvt_status_str(s),
                 s == CVT_ERR_INTERNAL ? " at " : "",
                 s == CVT_ERR_INTERNAL ? cvt_last_internal_error() : "");
    return s;
}

/* Integrates the current cells into L->mom; the L-inf energy too when
 * want_linf. */
static cvt_status integrate(cvt_lloyd *L, int want_linf)
{
    cvt_status s;
    if (L->cl) {
        s = cvt_cl_integrate(L->cl, &L->cells, L->xy, L->p.degree, want_linf, &L->mom);
        if (s != CVT_OK) snprintf(L->err, sizeof L->err, "%s", cvt_cl_error(L->cl));
    } else {
        s = cvt_integrate_serial(&L->cells, L->xy, L->rho, L->p.degree, want_linf, &L->mom);
        if (s == CVT_ERR_INPUT)
            snprintf(L->err, sizeof L->err, "the density is negative, NaN or infinite "
                     "somewhere in the domain");
    }
    return s;
}

cvt_status cvt_lloyd_step(cvt_lloyd *L, cvt_iter_info *info)
{
    memset(info, 0, sizeof *info);
    L->cells_current = 0;
    info->iter = ++L->iter;
    L->err[0] = 0;
    double t0 = cvt_now(), c0 = cvt_cpu_now();
    CVT_TRY(triangulate(L));
    info->repaired = L->dt.stats.repaired;
    double t1 = cvt_now(), c1 = cvt_cpu_now();
    CVT_TRY(cells(L));
    double t2 = cvt_now(), c2 = cvt_cpu_now();
    int want_linf = L->p.norm == CVT_NORM_LINF && L->p.energy_inf;
    CVT_TRY(integrate(L, want_linf));
    double t3 = cvt_now(), c3 = cvt_cpu_now();
    cvt_ksum e2 = {0, 0}, einf = {0, 0};
    double worst = 0.0;
    const cvt_cells *c = &L->cells;
    for (size_t i = 0; i < L->n; i++) {
        cvt_ksum_add(&e2, L->mom.e2[i]);
        if (want_linf) cvt_ksum_add(&einf, L->mom.einf[i]);
        double m = L->mom.mass[i];
        if (!(m > 0)) continue; /* a merged duplicate, or a massless cell: stays */
        double nx = L->mom.mx[i] / m, ny = L->mom.my[i] / m;
        double dx = nx - L->xy[2 * i], dy = ny - L->xy[2 * i + 1];
        size_t k0 = c->start[i];
        double area = cvt_clip_area(c->vx + k0, c->vy + k0, c->start[i + 1] - k0);
        if (area > 0) {
            double rel = sqrt((dx * dx + dy * dy) / area);
            if (rel > worst) worst = rel;
        }
        L->xy[2 * i] = nx;
        L->xy[2 * i + 1] = ny;
    }
    info->energy = cvt_ksum_get(&e2);
    info->energy_inf = want_linf ? cvt_ksum_get(&einf) : NAN;
    info->max_move = worst;
    double t4 = cvt_now(), c4 = cvt_cpu_now();
    info->t_triangulate = t1 - t0;
    info->t_cells = t2 - t1;
    info->t_centroids = t3 - t2;
    info->t_move = t4 - t3;
    info->c_triangulate = c1 - c0;
    info->c_cells = c2 - c1;
    info->c_centroids = c3 - c2;
    info->c_move = c4 - c3;
    return CVT_OK;
}

cvt_status cvt_lloyd_finish(cvt_lloyd *L)
{
    CVT_TRY(triangulate(L));
    CVT_TRY(cells(L));
    L->cells_current = 1;
    return CVT_OK;
}

cvt_status cvt_lloyd_energy(cvt_lloyd *L, double *e2, double *einf)
{
    L->err[0] = 0;
    if (!L->cells_current) CVT_TRY(cvt_lloyd_finish(L));
    int want_linf = L->p.norm == CVT_NORM_LINF;
    CVT_TRY(integrate(L, want_linf));
    cvt_ksum a = {0, 0}, b = {0, 0};
    for (size_t i = 0; i < L->n; i++) {
        cvt_ksum_add(&a, L->mom.e2[i]);
        if (want_linf) cvt_ksum_add(&b, L->mom.einf[i]);
    }
    if (e2) *e2 = cvt_ksum_get(&a);
    if (einf) *einf = want_linf ? cvt_ksum_get(&b) : NAN;
    return CVT_OK;
}

cvt_status cvt_lloyd_run(cvt_lloyd *L, int *done)
{
    *done = 0;
    for (int k = 0; k < L->p.iters; k++) {
        cvt_iter_info info;
        CVT_TRY(cvt_lloyd_step(L, &info));
        *done = k + 1;
        int stop = L->p.progress ? L->p.progress(L->p.progress_ctx, &info) : 0;
        if (stop || (L->p.tol > 0 && info.max_move < L->p.tol)) break;
    }
    return cvt_lloyd_finish(L);
}

const double *cvt_lloyd_points(const cvt_lloyd *L, size_t *n)
{
    if (n) *n = L->n;
    return L->xy;
}
const cvt_idx *cvt_lloyd_input_index(const cvt_lloyd *L) { return L->perm; }
const cvt_dt *cvt_lloyd_dt(const cvt_lloyd *L) { return &L->dt; }
const cvt_cells *cvt_lloyd_cells(const cvt_lloyd *L) { return &L->cells; }
const cvt_moments *cvt_lloyd_moments(const cvt_lloyd *L) { return &L->mom; }
const char *cvt_lloyd_backend(const cvt_lloyd *L) { return L->backend; }
const char *cvt_lloyd_error(const cvt_lloyd *L) { return L->err; }

/* ------------------------------------------------------------------ */

/* The largest density met on a grid of the domain's box (inside points). */
static double max_density(const cvt_domain *dom, const cvt_density *rho)
{
    enum { G = 128 };
    double x[G], y[G], r[G], best = 0.0;
    for (int j = 0; j < G; j++) {
        for (int i = 0; i < G; i++) {
            x[i] = dom->xmin + (dom->xmax - dom->xmin) * (i + 0.5) / G;
            y[i] = dom->ymin + (dom->ymax - dom->ymin) * (j + 0.5) / G;
        }
        cvt_density_eval(rho, G, x, y, r);
        for (int i = 0; i < G; i++) {
            double p[2] = {x[i], y[i]};
            if (r[i] > best && cvt_domain_contains(dom, p)) best = r[i];
        }
    }
    return best;
}

cvt_status cvt_lloyd_sample(const cvt_domain *dom, const cvt_density *rho,
                            size_t n, uint64_t seed, const cvt_allocator *a,
                            double **out)
{
    *out = NULL;
    double *xy = cvt_alloc(a, 2 * n * sizeof *xy);
    if (!xy) return CVT_ERR_NOMEM;
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    int uniform = cvt_density_is_uniform(rho);
    /* Points are drawn with density proportional to rho^(1/2), the point
     * density of a CVT in 2D (cells of diameter ~ rho^(-1/4) = h), so that
     * Lloyd starts with about the right number of points in each region
     * and only has local work left; drawing them by rho itself would put
     * far too many where h is small, and Lloyd moves points across a domain
     * only slowly.  The grid can miss a narrow peak: allow for it, and raise
     * the bound whenever a sample exceeds it (the first samples are then
     * slightly biased, which the iterations erase). */
    double bound = uniform ? 1.0 : 1.5 * sqrt(max_density(dom, rho));
    if (!(bound > 0)) {
        cvt_free(a, xy);
        return CVT_ERR_INPUT;
    }
    size_t k = 0;
    uint64_t tries = 0, limit = 100000ull * (uint64_t)n + 1000000ull;
    while (k < n && tries++ < limit) {
        double p[2];
        p[0] = dom->xmin + (dom->xmax - dom->xmin) * cvt_rng_uniform(&r);
        p[1] = dom->ymin + (dom->ymax - dom->ymin) * cvt_rng_uniform(&r);
        double u = cvt_rng_uniform(&r);
        if (!cvt_domain_contains(dom, p)) continue;
        if (!uniform) {
            double v;
            cvt_density_eval(rho, 1, &p[0], &p[1], &v);
            v = sqrt(v);
            if (v > bound) bound = v;
            if (u * bound > v) continue;
        }
        xy[2 * k] = p[0], xy[2 * k + 1] = p[1];
        k++;
    }
    if (k < n) {
        cvt_free(a, xy);
        return CVT_ERR_INPUT;
    }
    *out = xy;
    return CVT_OK;
}

size_t cvt_lloyd_count_from_size(const cvt_domain *dom, const cvt_density *rho)
{
    enum { G = 256 };
    double x[G], y[G], h[G];
    cvt_ksum sum = {0, 0};
    double dx = (dom->xmax - dom->xmin) / G, dy = (dom->ymax - dom->ymin) / G;
    for (int j = 0; j < G; j++) {
        for (int i = 0; i < G; i++) {
            x[i] = dom->xmin + dx * (i + 0.5);
            y[i] = dom->ymin + dy * (j + 0.5);
        }
        cvt_density_eval_h(rho, G, x, y, h);
        for (int i = 0; i < G; i++) {
            double p[2] = {x[i], y[i]};
            if (h[i] > 0 && isfinite(h[i]) && cvt_domain_contains(dom, p))
                cvt_ksum_add(&sum, dx * dy / (h[i] * h[i]));
        }
    }
    double n = cvt_ksum_get(&sum);
    if (!(n < 1e9)) n = 1e9;
    return n < 3 ? 3 : (size_t)(n + 0.5);
}
