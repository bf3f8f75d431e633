/* cvt_cells: Voronoi cells, clipped to the domain.  See cvt_cells.h.
 *
 * L2.  The cell of vertex i is the polygon of the circumcentres of the
 * triangles around i, in the counter-clockwise order of the fan.  Each
 * circumcentre is computed once per triangle, from the triangle's own
 * vertices, so the cells that share a Voronoi vertex share it bit for bit
 * and the cells tile the plane without gaps.  A cell whose fan has a ghost
 * (i on the hull: the cell is unbounded) or a circumcentre outside the
 * domain is rebuilt instead as the domain cut by the bisector half-plane of
 * each Delaunay neighbour (cvt_clip), all relative to the generator.
 *
 * L-infinity cells live in cvt_cells_linf.c.
 */
#include "cvt_cells.h"

#include "cvt_clip.h"

#include <float.h>
#include <math.h>
#include <string.h>

#define NXT(i) ((i) == 2 ? 0 : (i) + 1)

void cvt_cells_init(cvt_cells *c, const cvt_allocator *a)
{
    memset(c, 0, sizeof *c);
    c->alloc = a;
}

void cvt_cells_free(cvt_cells *c)
{
    const cvt_allocator *a = c->alloc;
    cvt_free(a, c->start);
    cvt_free(a, c->vx);
    cvt_free(a, c->vy);
    cvt_free(a, c->sx);
    cvt_free(a, c->sy);
    cvt_free(a, c->fan);
    cvt_free(a, c->cc);
    cvt_free(a, c->cc_in);
    cvt_free(a, c->edges);
    cvt_free(a, c->tvx);
    cvt_free(a, c->tvy);
    cvt_free(a, c->tstart);
    cvt_cells_init(c, a);
}

cvt_status cvt_cells_reserve_vertices(cvt_cells *c, size_t used, size_t extra)
{
    size_t need = used + extra;
    if (need <= c->cap_v) return CVT_OK;
    need += need / 2;
    size_t c1 = c->cap_v, c2 = c->cap_v;
    CVT_TRY(cvt_grow(c->alloc, (void **)&c->vx, &c1, need, sizeof(double)));
    CVT_TRY(cvt_grow(c->alloc, (void **)&c->vy, &c2, need, sizeof(double)));
    c->cap_v = c1 < c2 ? c1 : c2;
    return CVT_OK;
}

cvt_status cvt_cells_reserve_scratch(cvt_cells *c, size_t m)
{
    /* two ping-pong polygons of up to 2m + 1 vertices each */
    size_t need = 2 * (2 * m + 8);
    if (need > c->cap_s) {
        size_t c1 = c->cap_s, c2 = c->cap_s;
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->sx, &c1, need, sizeof(double)));
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->sy, &c2, need, sizeof(double)));
        c->cap_s = c1 < c2 ? c1 : c2;
    }
    if (m + 8 > c->cap_fan)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->fan, &c->cap_fan, m + 8, sizeof(cvt_idx)));
    return CVT_OK;
}

/* Circumcentre of (a, b, c), computed relative to a. */
static void circumcentre(const double *a, const double *b, const double *c,
                         double *ox, double *oy)
{
    double bx = b[0] - a[0], by = b[1] - a[1];
    double cx = c[0] - a[0], cy = c[1] - a[1];
    double d = 2.0 * (bx * cy - by * cx);
    double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
    *ox = a[0] + (cy * b2 - by * c2) / d;
    *oy = a[1] + (bx * c2 - cx * b2) / d;
}

/* The domain's edges k -> k+1 (counter-clockwise) as lines
 * nx x + ny y <= c, with unit outward normals: inside is where all hold. */
static cvt_status domain_edges(const cvt_domain *dom, cvt_cells *c)
{
    size_t m = dom->loop_start[1];
    if (3 * m > c->cap_edges)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->edges, &c->cap_edges, 3 * m, sizeof(double)));
    for (size_t k = 0; k < m; k++) {
        size_t l = k + 1 == m ? 0 : k + 1;
        double ex = dom->x[l] - dom->x[k], ey = dom->y[l] - dom->y[k];
        double len = sqrt(ex * ex + ey * ey);
        double nx = ey / len, ny = -ex / len;
        c->edges[3 * k] = nx, c->edges[3 * k + 1] = ny;
        c->edges[3 * k + 2] = nx * dom->x[k] + ny * dom->y[k];
    }
    return CVT_OK;
}

/* Is (x, y) in the convex domain, up to tol? */
static int in_convex(const double *edges, size_t m, double x, double y, double tol)
{
    for (size_t k = 0; k < m; k++)
        if (edges[3 * k] * x + edges[3 * k + 1] * y > edges[3 * k + 2] + tol) return 0;
    return 1;
}

/* The triangles around vertex i, counter-clockwise, into c->fan.  Returns
 * their number, or 0 on a broken structure; *ghost says if one is a ghost. */
static size_t walk_fan(const cvt_dt *dt, cvt_idx i, cvt_cells *c, int *ghost,
                       cvt_status *st)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    cvt_idx t0 = dt->vert_tri[i], t = t0;
    size_t m = 0, limit = dt->n_tri + dt->n_ghost;
    *ghost = 0;
    *st = CVT_OK;
    do {
        if (m + 1 >= c->cap_fan) {
            *st = cvt_cells_reserve_scratch(c, 2 * m + 16);
            if (*st != CVT_OK) return 0;
        }
        const cvt_idx *v = dt->tri_v + 3 * (size_t)t;
        int k = v[0] == i ? 0 : v[1] == i ? 1 : v[2] == i ? 2 : -1;
        if (k < 0 || m > limit) return 0;
        if (v[0] == inf || v[1] == inf || v[2] == inf) *ghost = 1;
        c->fan[m++] = t;
        t = dt->tri_adj[3 * (size_t)t + NXT(k)];
    } while (t != t0);
    return m;
}

/* The cell of generator i as the domain cut by its neighbours' bisectors. */
static cvt_status clip_cell(const cvt_dt *dt, const cvt_domain *dom, cvt_idx i,
                            size_t m, double tol, cvt_cells *c, size_t *cur)
{
    const cvt_idx inf = CVT_DT_INF(dt);
    const double gx = dt->xy[2 * (size_t)i], gy = dt->xy[2 * (size_t)i + 1];
    size_t nd = dom->loop_start[1];
    CVT_TRY(cvt_cells_reserve_scratch(c, nd + m + 4));
    size_t half = c->cap_s / 2;
    double *ax = c->sx, *ay = c->sy, *bx = c->sx + half, *by = c->sy + half;
    size_t k = nd;
    for (size_t q = 0; q < nd; q++) ax[q] = dom->x[q] - gx, ay[q] = dom->y[q] - gy;
    for (size_t f = 0; f < m && k; f++) {
        const cvt_idx *v = dt->tri_v + 3 * (size_t)c->fan[f];
        int li = v[0] == i ? 0 : v[1] == i ? 1 : 2;
        cvt_idx j = v[NXT(li)];
        if (j == inf) continue;
        double dx = dt->xy[2 * (size_t)j] - gx, dy = dt->xy[2 * (size_t)j + 1] - gy;
        k = cvt_clip_halfplane(ax, ay, k, dx, dy, 0.5 * (dx * dx + dy * dy), tol, bx, by);
        double *s = ax; ax = bx; bx = s;
        s = ay; ay = by; by = s;
    }
    CVT_TRY(cvt_cells_reserve_vertices(c, *cur, k));
    for (size_t q = 0; q < k; q++) {
        c->vx[*cur + q] = ax[q] + gx;
        c->vy[*cur + q] = ay[q] + gy;
    }
    *cur += k;
    return CVT_OK;
}

static cvt_status fill_l2(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                          double tol, int direct);

/* Are the generators numbered along a space-filling curve, or something as
 * local?  The mean step between consecutive generators is then about the
 * mean spacing, sqrt(area / n); in a random numbering it is about a third of
 * the extent, sqrt(n) times more.  The threshold, 8 spacings, sits far from
 * both (a Hilbert numbering gives 1-2). */
static int coherent(const double *xy, size_t n)
{
    if (n < 2) return 1;
    double x0 = xy[0], x1 = xy[0], y0 = xy[1], y1 = xy[1], walk = 0;
    for (size_t i = 1; i < n; i++) {
        const double x = xy[2 * i], y = xy[2 * i + 1];
        walk += fabs(x - xy[2 * i - 2]) + fabs(y - xy[2 * i - 1]);
        x0 = x < x0 ? x : x0, x1 = x > x1 ? x : x1;
        y0 = y < y0 ? y : y0, y1 = y > y1 ? y : y1;
    }
    double spacing = sqrt((x1 - x0) * (y1 - y0) / (double)n);
    return walk < 8.0 * spacing * (double)(n - 1);
}

static cvt_status build_l2(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                           double tol)
{
    size_t n = dt->n_points, nt = dt->n_tri, nd = dom->loop_start[1];
    if (nt > c->cap_cc / 2)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->cc, &c->cap_cc, 2 * nt, sizeof(double)));
    if (nt > c->cap_in)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->cc_in, &c->cap_in, nt, 1));
    CVT_TRY(domain_edges(dom, c));
    /* each circumcentre, and whether it lies in the domain, once per
     * triangle (three cells read it) */
    for (size_t t = 0; t < nt; t++) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        double x, y;
        circumcentre(dt->xy + 2 * (size_t)v[0], dt->xy + 2 * (size_t)v[1],
                     dt->xy + 2 * (size_t)v[2], &x, &y);
        c->cc[2 * t] = x, c->cc[2 * t + 1] = y;
        c->cc_in[t] = (unsigned char)in_convex(c->edges, nd, x, y, tol);
    }
    /* Cells are computed in the triangulation's insertion order, whose
     * rounds each follow a Hilbert curve, so neighbouring cells share
     * triangles in cache, and then put in generator order.  On randomly
     * numbered input this is ~4x faster at 1e6 points than walking the
     * generators in their own order; when the generators are themselves
     * numbered along a curve (the Lloyd engine renumbers them so, see
     * coherent) their own order is as good, and the cells are written in
     * place. */
    const cvt_idx *ord = dt->order;
    int direct = coherent(dt->xy, n);
    if (!direct) {
        if (n + 1 > c->cap_ts)
            CVT_TRY(cvt_grow(c->alloc, (void **)&c->tstart, &c->cap_ts, n + 1, sizeof(cvt_idx)));
        /* compute into the second pair of vertex arrays */
        double *sx = c->vx, *sy = c->vy;
        size_t scap = c->cap_v;
        c->vx = c->tvx, c->vy = c->tvy, c->cap_v = c->cap_t;
        c->tvx = sx, c->tvy = sy, c->cap_t = scap;
    }
    cvt_status st = fill_l2(dt, dom, c, tol, direct);
    if (!direct) {
        /* back: vx/vy are the output again, tvx/tvy hold the cells in
         * insertion order */
        double *sx = c->vx, *sy = c->vy;
        size_t scap = c->cap_v;
        c->vx = c->tvx, c->vy = c->tvy, c->cap_v = c->cap_t;
        c->tvx = sx, c->tvy = sy, c->cap_t = scap;
    }
    CVT_TRY(st);
    if (direct) return CVT_OK;
    size_t total = c->tstart[n];
    CVT_TRY(cvt_cells_reserve_vertices(c, 0, total));
    c->start[0] = 0;
    for (size_t k = 0; k < n; k++) c->start[ord[k] + 1] = c->tstart[k + 1] - c->tstart[k];
    for (size_t i = 0; i < n; i++) c->start[i + 1] += c->start[i];
    for (size_t k = 0; k < n; k++) {
        size_t from = c->tstart[k], m = c->tstart[k + 1] - from, to = c->start[ord[k]];
        memcpy(c->vx + to, c->tvx + from, m * sizeof(double));
        memcpy(c->vy + to, c->tvy + from, m * sizeof(double));
    }
    return CVT_OK;
}

/* The cells one by one: with `direct` in generator order, into start[];
 * otherwise in insertion order (position k is generator dt->order[k]), into
 * tstart[]. */
static cvt_status fill_l2(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                          double tol, int direct)
{
    size_t n = dt->n_points;
    cvt_idx *starts = direct ? c->start : c->tstart;
    CVT_TRY(cvt_cells_reserve_vertices(c, 0, 6 * n + 64));
    size_t cur = 0;
    c->n_clipped = 0;
    for (size_t k = 0; k < n; k++) {
        size_t i = direct ? k : dt->order[k];
        starts[k] = (cvt_idx)cur;
        if (dt->dup_of[i] != i) continue;
        int ghost;
        cvt_status st;
        size_t m = walk_fan(dt, (cvt_idx)i, c, &ghost, &st);
        CVT_TRY(st);
        CVT_ASSERT(m >= 2);
        int inside = !ghost;
        for (size_t f = 0; f < m && inside; f++) inside = c->cc_in[c->fan[f]];
        if (!inside) {
            CVT_TRY(clip_cell(dt, dom, (cvt_idx)i, m, tol, c, &cur));
            c->n_clipped++;
            continue;
        }
        CVT_TRY(cvt_cells_reserve_vertices(c, cur, m));
        size_t k0 = cur;
        for (size_t f = 0; f < m; f++) {
            cvt_idx t = c->fan[f];
            double x = c->cc[2 * (size_t)t], y = c->cc[2 * (size_t)t + 1];
            /* cocircular neighbours give one Voronoi vertex several times */
            if (cur > k0 && fabs(x - c->vx[cur - 1]) <= tol && fabs(y - c->vy[cur - 1]) <= tol)
                continue;
            c->vx[cur] = x, c->vy[cur] = y;
            cur++;
        }
        while (cur - k0 > 1 && fabs(c->vx[cur - 1] - c->vx[k0]) <= tol &&
               fabs(c->vy[cur - 1] - c->vy[k0]) <= tol)
            cur--;
    }
    starts[n] = (cvt_idx)cur;
    return CVT_OK;
}

cvt_status cvt_cells_build(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c)
{
    if (!dt->built || !dom->convex || dom->n_loops != 1) return CVT_ERR_INPUT;
    size_t n = dt->n_points;
    if (n + 1 > c->cap_n)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->start, &c->cap_n, n + 1, sizeof(cvt_idx)));
    c->n = n;
    double w = dom->xmax - dom->xmin, h = dom->ymax - dom->ymin;
    double tol = 64.0 * DBL_EPSILON * (w > h ? w : h);
    if (dt->norm == CVT_NORM_LINF) return cvt_cells_build_linf(dt, dom, c);
    return build_l2(dt, dom, c, tol);
}
