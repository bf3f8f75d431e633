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
 * Generators numbered along a curve are walked in their own order
 * (fill_direct); any other numbering is walked in the triangulation's
 * insertion order, each cell written to its row laid out beforehand
 * (fill_scattered).  Both give the same cells, bit for bit.  On threads
 * (cvt_cells_set_threads) the work is shared out by fixed pieces, and the
 * cells are the same again (see build_threaded).
 *
 * L-infinity cells live in cvt_cells_linf.c; the structure itself (made,
 * freed, given threads, its buffers grown) in cvt_cells_room.c.
 */
#include "cvt_cells.h"

#include "cvt_clip.h"

#include <float.h>
#include <math.h>
#include <string.h>

#define NXT(i) ((i) == 2 ? 0 : (i) + 1)

/* The fan walk runs once a cell: inlined into the loops over the cells. */
#if defined(__GNUC__)
#define CELL_INLINE inline __attribute__((always_inline))
#define CELL_NOINLINE __attribute__((noinline))
#else
#define CELL_INLINE inline
#define CELL_NOINLINE
#endif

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

/* The triangles around vertex i, counter-clockwise from t0 = vert_tri[i],
 * into c->fan.  Returns their number, or 0 on a broken structure; *ghost
 * says if one is a ghost (the ghosts come after the finite triangles). */
static CELL_INLINE size_t walk_fan(const cvt_dt *dt, cvt_idx i, cvt_idx t0, cvt_cells *c, int *ghost,
                       cvt_status *st)
{
    const cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    cvt_idx t = t0, nt = (cvt_idx)dt->n_tri;
    size_t m = 0, limit = dt->n_tri + dt->n_ghost;
    int g = 0;
    *ghost = 0;
    *st = CVT_OK;
    do {
        if (m + 1 >= c->cap_fan) {
            *st = cvt_cells_reserve_scratch(c, 2 * m + 16);
            if (*st != CVT_OK) return 0;
        }
        if (m > limit) return 0;
        const cvt_idx *v = tv + 3 * (size_t)t, *a = ta + 3 * (size_t)t;
        /* the next triangle is across the edge from i to the vertex before
         * it: the neighbour opposite the vertex after it (loaded with the
         * vertices, then picked) */
        cvt_idx a0 = a[0], a1 = a[1], a2 = a[2];
        g |= t >= nt;
        c->fan[m++] = t;
        t = v[0] == i ? a1 : v[1] == i ? a2 : v[2] == i ? a0 : CVT_NONE;
        if (t == CVT_NONE) return 0;
    } while (t != t0);
    *ghost = g;
    return m;
}

/* The cell of generator i as the domain cut by its neighbours' bisectors,
 * relative to the generator; *px, *py point to its k vertices in c's
 * scratch (valid until the next clip). */
static cvt_status clip_cell(const cvt_dt *dt, const cvt_domain *dom, cvt_idx i,
                            size_t m, double tol, cvt_cells *c, double **px,
                            double **py, size_t *nk)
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
    *px = ax, *py = ay, *nk = k;
    return CVT_OK;
}

/* The circumcentres of a fan of m triangles into ox, oy (room for m), less
 * repeats: cocircular neighbours give one Voronoi vertex several times, so
 * a circumcentre within tol of the last one kept is dropped, and so are the
 * last ones while within tol of the first.  Returns how many are kept. */
static size_t fan_vertices(const double *cc, const cvt_idx *fan, size_t m, double tol,
                           double *ox, double *oy)
{
    size_t k = 0;
    for (size_t f = 0; f < m; f++) {
        cvt_idx t = fan[f];
        double x = cc[2 * (size_t)t], y = cc[2 * (size_t)t + 1];
        if (k > 0 && fabs(x - ox[k - 1]) <= tol && fabs(y - oy[k - 1]) <= tol) continue;
        ox[k] = x, oy[k] = y;
        k++;
    }
    while (k > 1 && fabs(ox[k - 1] - ox[0]) <= tol && fabs(oy[k - 1] - oy[0]) <= tol) k--;
    return k;
}

/* The walk around i and fan_vertices in one loop, into a row of m
 * vertices, for a cell expected to have one per triangle around i, none of
 * them with its circumcentre out of the domain (fill_scattered marked the
 * generators of those): 1 when the fan closes after exactly m finite
 * triangles and no circumcentre repeats (the row is the cell), else 0 (the
 * row is partly written, the caller builds the cell with l2_cell). */
static CELL_INLINE int walk_row(const cvt_dt *dt, const double *cc, double tol, cvt_idx i, cvt_idx t0,
                                size_t m, double *ox, double *oy)
{
    const cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    const cvt_idx nt = (cvt_idx)dt->n_tri;
    cvt_idx t = t0;
    if (m < 2 || t >= nt) return 0;
    double x0 = cc[2 * (size_t)t], y0 = cc[2 * (size_t)t + 1], lx = x0, ly = y0;
    for (size_t f = 0;;) {
        const cvt_idx *v = tv + 3 * (size_t)t, *a = ta + 3 * (size_t)t;
        cvt_idx a0 = a[0], a1 = a[1], a2 = a[2];
        ox[f] = lx, oy[f] = ly;
        t = v[0] == i ? a1 : v[1] == i ? a2 : v[2] == i ? a0 : CVT_NONE;
        if (++f == m) break;
        if (t >= nt || t == t0) return 0; /* a ghost, a broken or a short fan */
        double x = cc[2 * (size_t)t], y = cc[2 * (size_t)t + 1];
        if (fabs(x - lx) <= tol && fabs(y - ly) <= tol) return 0;
        lx = x, ly = y;
    }
    return t == t0 && !(fabs(lx - x0) <= tol && fabs(ly - y0) <= tol);
}

/* Is the fan's cell unbounded or reaching out of the domain? */
static int fan_clipped(const unsigned char *cc_in, const cvt_idx *fan, size_t m, int ghost)
{
    if (ghost) return 1;
    for (size_t f = 0; f < m; f++)
        if (!cc_in[fan[f]]) return 1;
    return 0;
}

/* The cell of generator i (not a duplicate) in scratch: *px, *py point to
 * its *nk vertices, valid until the next call; *clipped says if it needed
 * the clip. */
static cvt_status l2_cell(const cvt_dt *dt, const cvt_domain *dom, cvt_idx i, double tol,
                          cvt_cells *c, double **px, double **py, size_t *nk, int *clipped)
{
    int ghost;
    cvt_status st;
    size_t m = walk_fan(dt, i, dt->vert_tri[i], c, &ghost, &st);
    CVT_TRY(st);
    CVT_ASSERT(m >= 2);
    *clipped = fan_clipped(c->cc_in, c->fan, m, ghost);
    if (*clipped) {
        CVT_TRY(clip_cell(dt, dom, i, m, tol, c, px, py, nk));
        const double gx = dt->xy[2 * (size_t)i], gy = dt->xy[2 * (size_t)i + 1];
        for (size_t q = 0; q < *nk; q++) (*px)[q] += gx, (*py)[q] += gy;
        return CVT_OK;
    }
    CVT_TRY(cvt_cells_reserve_scratch(c, m));
    *px = c->sx, *py = c->sy;
    *nk = fan_vertices(c->cc, c->fan, m, tol, c->sx, c->sy);
    return CVT_OK;
}

/* Are the generators numbered along a space-filling curve, or something as
 * local?  The mean step between consecutive generators is then about the
 * mean spacing, sqrt(area / n); in a random numbering it is about a third of
 * the extent, sqrt(n) times more.  The threshold, 8 spacings, sits far from
 * both (a Hilbert numbering gives 1-2). */
typedef struct walk_part {
    double walk, x0, x1, y0, y1;
} walk_part;

/* The steps from generator i0 - 1 (when there is one) to i1 - 1 added up,
 * and their bounding box. */
static CELL_INLINE walk_part numbering_walk(const double *xy, size_t i0, size_t i1)
{
    size_t a = i0 ? i0 - 1 : 0;
    walk_part p = {0, xy[2 * a], xy[2 * a], xy[2 * a + 1], xy[2 * a + 1]};
    for (size_t i = a + 1; i < i1; i++) {
        const double x = xy[2 * i], y = xy[2 * i + 1];
        p.walk += fabs(x - xy[2 * i - 2]) + fabs(y - xy[2 * i - 1]);
        p.x0 = x < p.x0 ? x : p.x0, p.x1 = x > p.x1 ? x : p.x1;
        p.y0 = y < p.y0 ? y : p.y0, p.y1 = y > p.y1 ? y : p.y1;
    }
    return p;
}

static int coherent_walk(walk_part p, size_t n)
{
    double spacing = sqrt((p.x1 - p.x0) * (p.y1 - p.y0) / (double)n);
    return p.walk < 8.0 * spacing * (double)(n - 1);
}

static int coherent(const double *xy, size_t n)
{
    if (n < 2) return 1;
    return coherent_walk(numbering_walk(xy, 0, n), n);
}

/* The cell of generator i (not a duplicate) written at *cur of c's
 * vertices (*cur moved past it), made in c's scratch from the
 * circumcentres in sh; *clipped counts it when it needed the clip. */
static cvt_status put_cell_slow(const cvt_dt *dt, const cvt_domain *dom, const cvt_cells *sh,
                                cvt_cells *c, double tol, cvt_idx i, size_t *cur,
                                size_t *clipped)
{
    int ghost;
    cvt_status st;
    size_t m = walk_fan(dt, i, dt->vert_tri[i], c, &ghost, &st);
    CVT_TRY(st);
    CVT_ASSERT(m >= 2);
    if (fan_clipped(sh->cc_in, c->fan, m, ghost)) {
        double *ax, *ay;
        size_t k;
        CVT_TRY(clip_cell(dt, dom, i, m, tol, c, &ax, &ay, &k));
        CVT_TRY(cvt_cells_reserve_vertices(c, *cur, k));
        const double gx = dt->xy[2 * (size_t)i], gy = dt->xy[2 * (size_t)i + 1];
        double *vx = c->vx + *cur, *vy = c->vy + *cur;
        for (size_t q = 0; q < k; q++) vx[q] = ax[q] + gx, vy[q] = ay[q] + gy;
        *cur += k;
        ++*clipped;
        return CVT_OK;
    }
    CVT_TRY(cvt_cells_reserve_vertices(c, *cur, m));
    *cur += fan_vertices(sh->cc, c->fan, m, tol, c->vx + *cur, c->vy + *cur);
    return CVT_OK;
}

/* put_cell for a cell inside the domain, the walk around i and
 * fan_vertices in one loop written straight to c's vertices: the same
 * vertices as put_cell_slow, which takes over (from the start) at a
 * ghost, a circumcentre out of the domain, a broken fan or a full array. */
static CELL_INLINE cvt_status put_cell(const cvt_dt *dt, const cvt_domain *dom,
                                       const cvt_cells *sh, cvt_cells *c, double tol, cvt_idx i,
                                       size_t *cur, size_t *clipped)
{
    const cvt_idx *tv = dt->tri_v, *ta = dt->tri_adj;
    const cvt_idx nt = (cvt_idx)dt->n_tri, t0 = dt->vert_tri[i];
    const double *cc = sh->cc;
    const unsigned char *in = sh->cc_in;
    const size_t at = *cur, room = c->cap_v > at ? c->cap_v - at : 0;
    double *ox = c->vx + at, *oy = c->vy + at;
    size_t k = 0, f = 0;
    cvt_idx t = t0;
    do {
        if (t >= nt || !in[t] || k >= room || f > nt) goto slow;
        const cvt_idx *v = tv + 3 * (size_t)t, *a = ta + 3 * (size_t)t;
        cvt_idx a0 = a[0], a1 = a[1], a2 = a[2];
        double x = cc[2 * (size_t)t], y = cc[2 * (size_t)t + 1];
        if (!(k > 0 && fabs(x - ox[k - 1]) <= tol && fabs(y - oy[k - 1]) <= tol))
            ox[k] = x, oy[k] = y, k++;
        f++;
        t = v[0] == i ? a1 : v[1] == i ? a2 : v[2] == i ? a0 : CVT_NONE;
    } while (t != t0);
    if (f < 2) goto slow;
    while (k > 1 && fabs(ox[k - 1] - ox[0]) <= tol && fabs(oy[k - 1] - oy[0]) <= tol) k--;
    *cur = at + k;
    return CVT_OK;
slow:
    return put_cell_slow(dt, dom, sh, c, tol, i, cur, clipped);
}

/* The cells of generators i0 .. i1 - 1 one after the other into c's
 * vertices from *cur on, each row's start (in c's vertices) in start[i]. */
static cvt_status cells_range(const cvt_dt *dt, const cvt_domain *dom, const cvt_cells *sh,
                              cvt_cells *c, double tol, size_t i0, size_t i1, cvt_idx *start,
                              size_t *cur, size_t *clipped)
{
    size_t at = *cur, made = *clipped;
    for (size_t i = i0; i < i1; i++) {
        start[i] = (cvt_idx)at;
        if (dt->dup_of[i] != i) continue;
        CVT_TRY(put_cell(dt, dom, sh, c, tol, (cvt_idx)i, &at, &made));
    }
    *cur = at, *clipped = made;
    return CVT_OK;
}

/* Generators numbered along a curve: the cells one by one in their own
 * order, each written where the last one ended. */
static cvt_status fill_direct(const cvt_dt *dt, const cvt_domain *dom, cvt_cells *c,
                              double tol)
{
    size_t n = dt->n_points, cur = 0, made = 0;
    CVT_TRY(cvt_cells_reserve_vertices(c, 0, 6 * n + 64));
    CVT_TRY(cells_range(dt, dom, c, c, tol, 0, n, c->start, &cur, &made));
    c->start[n] = (cvt_idx)cur;
    c->n_clipped = made;
    return CVT_OK;
}

/* Row lengths while counting: one byte a generator (a megabyte at 1e6
 * points, which stays in cache), with MARKED for a generator whose cell is
 * to be built to count it, and anything from MARKED - 1 on counted that way
 * too. */
enum { MARKED = 255 };

static void mark(unsigned char *cnt, cvt_idx *marked, size_t *n_marked, cvt_idx v)
{
    if (cnt[v] == MARKED) return;
    cnt[v] = MARKED;
    marked[(*n_marked)++] = v;
}

static void count(unsigned char *cnt, cvt_idx *marked, size_t *n_marked, cvt_idx v)
{
    if (cnt[v] < MARKED - 1) cnt[v]++;
    else mark(cnt, marked, n_marked, v);
}

/* The rows closed up after short ones (fill_scattered's records in
 * c->tstart, its flags after them): each row's length is its room, or, for
 * a short one (flag 1), what it noted in its record. */
static void close_rows(cvt_cells *c, size_t n)
{
    const cvt_idx *rec = c->tstart;
    const unsigned char *cnt = (const unsigned char *)(c->tstart + 2 * n + 1);
    double *vx = c->vx, *vy = c->vy;
    size_t cur = 0;
    for (size_t i = 0; i < n; i++) {
        size_t from = rec[2 * i], len = cnt[i] ? rec[2 * i + 1] : rec[2 * i + 2] - from;
        c->start[i] = (cvt_idx)cur;
        if (cur != from) {
            memmove(vx + cur, vx + from, len * sizeof *vx);
            memmove(vy + cur, vy + from, len * sizeof *vy);
        }
        cur += len;
    }
    c->start[n] = (cvt_idx)cur;
}

/* Generators numbered any other way.  Walking them in their own order would
 * jump across the triangulation at every cell (about 4x slower at 1e6
 * points than the insertion order, whose rounds each follow a Hilbert
 * curve), so the cells are made in insertion order and written straight to
 * their rows in generator order, which needs every row's length first.
 * Most cells have one vertex per triangle around the generator: those
 * lengths are counted over the triangles, while the circumcentres are
 * computed.  The others, marked there, are built on the side to count
 * them: the cells that need the clip (a ghost or a circumcentre out of the
 * domain around the generator).  Then the rows are laid out, the marked
 * cells copied to theirs, and the other cells built and written to their
 * rows (reading the inputs of the next cells ahead).
 *
 * A cell with a repeated vertex (two circumcentres within tol across an
 * edge of the generator: four generators cocircular to within rounding,
 * everywhere on an exact grid, practically never on random points) is
 * shorter than its row; it is noted, and the rows are closed up at the end
 * (one pass over the vertices, in place: rows only move towards the
 * front).  Kept out of build_l2: inlined there it ran 2-3% slower at 1e5
 * points (the same instructions, laid out otherwise). */
static CELL_NOINLINE cvt_status fill_scattered(const cvt_dt *dt, const cvt_domain *dom,
                                               cvt_cells *c, double tol, size_t nd)
{
    c->n_clipped = 0;
    size_t n = dt->n_points, nt = dt->n_tri, ng = dt->n_ghost;
    /* scratch: the rows and first triangles (2n + 1 words), the byte
     * counts, the marked generators (up to n) */
    size_t cw = (n + sizeof(cvt_idx) - 1) / sizeof(cvt_idx), words = 3 * n + 1 + cw;
    if (words > c->cap_ts)
        CVT_TRY(cvt_grow(c->alloc, (void **)&c->tstart, &c->cap_ts, words, sizeof(cvt_idx)));
    unsigned char *cnt = (unsigned char *)(c->tstart + 2 * n + 1);
    cvt_idx *marked = c->tstart + 2 * n + 1 + cw;
    size_t n_marked = 0;
    memset(cnt, 0, n);
    const double *xy = dt->xy;
    double *cc = c->cc;
    enum { TRI_AHEAD = 8 };
    for (size_t t = 0; t < nt; t++) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        if (t + TRI_AHEAD < nt)
            for (int q = 0; q < 3; q++) {
                cvt_idx w = v[3 * TRI_AHEAD + q];
                __builtin_prefetch(xy + 2 * (size_t)w);
                __builtin_prefetch(cnt + w, 1);
            }
        double x, y;
        circumcentre(xy + 2 * (size_t)v[0], xy + 2 * (size_t)v[1], xy + 2 * (size_t)v[2], &x, &y);
        cc[2 * t] = x, cc[2 * t + 1] = y;
        int in = in_convex(c->edges, nd, x, y, tol);
        c->cc_in[t] = (unsigned char)in;
        for (int q = 0; q < 3; q++) count(cnt, marked, &n_marked, v[q]);
        if (!in)
            for (int q = 0; q < 3; q++) mark(cnt, marked, &n_marked, v[q]);
    }
    for (size_t t = nt; t < nt + ng; t++)
        mark(cnt, marked, &n_marked, dt->tri_v[3 * t]),
            mark(cnt, marked, &n_marked, dt->tri_v[3 * t + 1]);
    /* the marked cells one after the other into tvx, tvy */
    size_t side = 0;
    for (size_t q = 0; q < n_marked; q++) {
        cvt_idx i = marked[q];
        double *px, *py;
        size_t k;
        int clipped;
        CVT_TRY(l2_cell(dt, dom, i, tol, c, &px, &py, &k, &clipped));
        if (side + k > c->cap_t) {
            size_t c1 = c->cap_t, c2 = c->cap_t, need = 2 * (side + k) + 64;
            CVT_TRY(cvt_grow(c->alloc, (void **)&c->tvx, &c1, need, sizeof(double)));
            CVT_TRY(cvt_grow(c->alloc, (void **)&c->tvy, &c2, need, sizeof(double)));
            c->cap_t = c1 < c2 ? c1 : c2;
        }
        memcpy(c->tvx + side, px, k * sizeof(double));
        memcpy(c->tvy + side, py, k * sizeof(double));
        side += k;
        c->start[i + 1] = (cvt_idx)k;
        c->n_clipped += (size_t)clipped;
    }
    /* the rows, and next to each row's start the generator's first
     * triangle (none for a marked one, already made): one place to read
     * per cell below */
    cvt_idx *rec = c->tstart;
    c->start[0] = 0;
    for (size_t i = 0; i < n; i++) {
        int mk = cnt[i] == MARKED;
        c->start[i + 1] = c->start[i] + (mk ? c->start[i + 1] : cnt[i]);
        rec[2 * i] = c->start[i], rec[2 * i + 1] = mk ? CVT_NONE : dt->vert_tri[i];
    }
    rec[2 * n] = c->start[n];
    memset(cnt, 0, n); /* from here: 1 for a row written short */
    CVT_TRY(cvt_cells_reserve_vertices(c, 0, c->start[n]));
    side = 0;
    for (size_t q = 0; q < n_marked; q++) {
        cvt_idx i = marked[q];
        size_t k = c->start[i + 1] - c->start[i];
        memcpy(c->vx + c->start[i], c->tvx + side, k * sizeof(double));
        memcpy(c->vy + c->start[i], c->tvy + side, k * sizeof(double));
        side += k;
    }
    enum { AHEAD = 16, NEAR = 6 };
    size_t shorts = 0;
    const cvt_idx *ord = dt->order;
    double *vx = c->vx, *vy = c->vy;
    for (size_t k = 0; k < n; k++) {
        if (k + AHEAD < n) __builtin_prefetch(rec + 2 * (size_t)ord[k + AHEAD]);
        if (k + NEAR < n) {
            const cvt_idx *r = rec + 2 * (size_t)ord[k + NEAR];
            if (r[1] != CVT_NONE) {
                __builtin_prefetch(dt->tri_v + 3 * (size_t)r[1]);
                __builtin_prefetch(dt->tri_adj + 3 * (size_t)r[1]);
            }
            __builtin_prefetch(vx + r[0], 1);
            __builtin_prefetch(vy + r[0], 1);
        }
        cvt_idx i = ord[k];
        const cvt_idx *r = rec + 2 * (size_t)i;
        if (r[1] == CVT_NONE) continue; /* a duplicate, or marked */
        size_t row = r[0], room = r[2] - row;
        if (walk_row(dt, cc, tol, i, r[1], room, vx + row, vy + row)) continue;
        double *px, *py;
        size_t nk;
        int clipped;
        CVT_TRY(l2_cell(dt, dom, i, tol, c, &px, &py, &nk, &clipped));
        CVT_ASSERT(nk <= room);
        memcpy(vx + row, px, nk * sizeof *vx);
        memcpy(vy + row, py, nk * sizeof *vy);
        c->n_clipped += (size_t)clipped;
        if (nk < room) rec[2 * (size_t)i + 1] = (cvt_idx)nk, cnt[i] = 1, shorts++;
    }
    if (shorts) close_rows(c, n);
    return CVT_OK;
}

/* Each circumcentre of triangles t0 .. t1 - 1, and whether it lies in the
 * domain, once per triangle (three cells read it). */
static void circumcentres(const cvt_dt *dt, cvt_cells *c, size_t nd, double tol, size_t t0,
                          size_t t1)
{
    for (size_t t = t0; t < t1; t++) {
        const cvt_idx *v = dt->tri_v + 3 * t;
        double x, y;
        circumcentre(dt->xy + 2 * (size_t)v[0], dt->xy + 2 * (size_t)v[1],
                     dt->xy + 2 * (size_t)v[2], &x, &y);
        c->cc[2 * t] = x, c->cc[2 * t + 1] = y;
        c->cc_in[t] = (unsigned char)in_convex(c->edges, nd, x, y, tol);
    }
}

/* The threaded build (cvt_cells_set_threads).  Every phase goes piece by
 * piece, the pieces handed out in turn (an atomic counter), and what a
 * piece makes depends on the piece alone, never on the thread that took
 * it or on the others:
 *   - the numbering test (job_walk), by WALK_PIECES pieces;
 * numbered along a curve (fill_direct's way):
 *   - the circumcentres, by blocks of CC_BLOCK triangles (job_cc);
 *   - the cells, by pieces of 2^shift generators, each piece's cells one
 *     after the other in the arrays of the thread that took it; thread 0
 *     takes them from the front, into the output itself, the others from
 *     the back (job_cells);
 *   - the other threads' pieces copied into place, their rows' starts
 *     moved with them (job_join);
 * numbered any other way (fill_scattered's way):
 *   - the circumcentres and the row lengths counted over the triangles,
 *     by blocks, each thread into byte counts of its own (job_count);
 *   - by pieces of generators, the counts added up, the marked cells made
 *     on the side and the pieces' row lengths summed (job_merge), then the
 *     rows' starts and records, the marked cells copied to their rows
 *     (job_starts);
 *   - the other cells made into their rows, by pieces of the insertion
 *     order (job_rows), short rows noted; then closed up (close_rows, in
 *     the calling thread: one pass over the vertices, for sets with
 *     cocircular generators only, such as a lattice).
 * Every cell is the one the serial code makes (the same circumcentres,
 * fan, clip and tolerance), so the cells are the same, bit for bit, on
 * any number of threads.  What else stays serial is small: the domain's
 * edges, the threads' scratch sized, sums over the pieces. */
enum { MIN_THREADED = 2048, CC_SHIFT = 13, CC_BLOCK = 1 << CC_SHIFT, WALK_PIECES = 64 };

typedef struct crew {
    cvt_cells *c;
    const cvt_dt *dt;
    const cvt_domain *dom;
    double tol;
    size_t nd;               /* the domain's vertices */
    int threads, shift;
    size_t piece;            /* generators a piece, 2^shift */
    size_t room;             /* vertices a piece of cells is taken to need at most */
    int scattered;           /* numbered at random: fill_scattered's way */
    /* the pieces: who[k] made piece k, at lo[k] .. hi[k] of its arrays,
     * going to off[k] of the output (numbered at random: who and lo for
     * the marked cells of generator piece k, off[k] first the sum of its
     * row lengths) */
    size_t *who, *lo, *hi, *off;
    walk_part walks[WALK_PIECES]; /* the numbering test, by pieces */
    size_t made[CVT_POOL_MAX], shorts[CVT_POOL_MAX]; /* a thread's, set at its end */
    cvt_pieces P;            /* the current phase's pieces (the cells': from both ends) */
} crew;





/* The numbering test's walk by WALK_PIECES pieces of generators (the
 * sums then added in piece order: the same on any number of threads; the
 * rounding may differ from the serial test's, which at worst picks the
 * other way, with the same cells). */
static void job_walk(void *arg, int w)
{
    (void)w;
    crew *K = arg;
    const size_t n = K->dt->n_points;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;)
        K->walks[k] = numbering_walk(K->dt->xy, k * n / WALK_PIECES, (k + 1) * n / WALK_PIECES);
}

/* The circumcentres of a block of triangles. */
static void job_cc(void *arg, int w)
{
    (void)w;
    crew *K = arg;
    const size_t nt = K->dt->n_tri;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        size_t t0 = k << CC_SHIFT, t1 = t0 + CC_BLOCK < nt ? t0 + CC_BLOCK : nt;
        circumcentres(K->dt, K->c, K->nd, K->tol, t0, t1);
    }
}

/* Numbered at random (fill_scattered on threads): the circumcentres of a
 * block of triangles, and the row lengths counted over them into this
 * thread's own byte counts (work[w].tstart: MARKED for a generator whose
 * cell is to be built to count it, as in fill_scattered; the ghosts marked
 * with block 0).  The counts are added up after, which is exact. */
static void job_count(void *arg, int w)
{
    enum { TRI_AHEAD = 8 };
    crew *K = arg;
    const cvt_dt *dt = K->dt;
    cvt_cells *c = K->c;
    unsigned char *cnt = (unsigned char *)c->work[w].tstart;
    const size_t nt = dt->n_tri, ng = dt->n_ghost, nd = K->nd;
    const double *xy = dt->xy, *edges = c->edges, tol = K->tol;
    double *cc = c->cc;
    unsigned char *cc_in = c->cc_in;
    memset(cnt, 0, dt->n_points);
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        size_t t0 = k << CC_SHIFT, t1 = t0 + CC_BLOCK < nt ? t0 + CC_BLOCK : nt;
        for (size_t t = t0; t < t1; t++) {
            const cvt_idx *v = dt->tri_v + 3 * t;
            if (t + TRI_AHEAD < t1)
                for (int q = 0; q < 3; q++) {
                    cvt_idx u = v[3 * TRI_AHEAD + q];
                    __builtin_prefetch(xy + 2 * (size_t)u);
                    __builtin_prefetch(cnt + u, 1);
                }
            double x, y;
            circumcentre(xy + 2 * (size_t)v[0], xy + 2 * (size_t)v[1], xy + 2 * (size_t)v[2], &x, &y);
            cc[2 * t] = x, cc[2 * t + 1] = y;
            int in = in_convex(edges, nd, x, y, tol);
            cc_in[t] = (unsigned char)in;
            if (!in) {
                cnt[v[0]] = cnt[v[1]] = cnt[v[2]] = MARKED;
                continue;
            }
            for (int q = 0; q < 3; q++) cnt[v[q]] += cnt[v[q]] < MARKED;
        }
        if (k == 0)
            for (size_t t = nt; t < nt + ng; t++)
                cnt[dt->tri_v[3 * t]] = cnt[dt->tri_v[3 * t + 1]] = MARKED;
    }
}

static void job_cells(void *arg, int w)
{
    crew *K = arg;
    cvt_cells *c = K->c, *own = w ? &c->work[w] : c;
    const size_t n = K->dt->n_points;
    cvt_status st = CVT_OK; /* own's room was made first (cvt_cells_thread_room) */
    /* counters in this thread's own variables (the crew's share lines) */
    size_t cur = 0, made = 0;
    /* a thread past the first takes no piece its room left might not
     * hold (cvt_cells_share_room); the caller's thread makes the rest */
    for (size_t k; st == CVT_OK && (w == 0 || cur + K->room <= own->cap_v) &&
                   (k = cvt_pieces_next_end(&K->P, w == 0)) < K->P.count;) {
        size_t i0 = k << K->shift, i1 = i0 + K->piece < n ? i0 + K->piece : n;
        K->who[k] = (size_t)w, K->lo[k] = cur;
        st = cells_range(K->dt, K->dom, c, own, K->tol, i0, i1, c->start, &cur, &made);
        K->hi[k] = cur;
    }
    if (st != CVT_OK) cvt_pieces_fail(&K->P, st);
    K->made[w] = made;
}

/* Numbered along a curve: piece k copied to its place in the output, its
 * rows' starts moved with it. */
static void job_join(void *arg, int w)
{
    (void)w;
    crew *K = arg;
    cvt_cells *c = K->c;
    const size_t n = K->dt->n_points;
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        if (K->who[k] == 0) continue; /* made in place */
        const cvt_cells *from = &c->work[K->who[k]];
        const size_t lo = K->lo[k], m = K->hi[k] - lo, off = K->off[k];
        memcpy(c->vx + off, from->vx + lo, m * sizeof *c->vx);
        memcpy(c->vy + off, from->vy + lo, m * sizeof *c->vy);
        const size_t i0 = k << K->shift, i1 = i0 + K->piece < n ? i0 + K->piece : n;
        const cvt_idx shift = (cvt_idx)(off - lo);
        for (size_t i = i0; i < i1; i++) c->start[i] += shift; /* modulo 2^32: exact */
    }
}

/* Numbered at random: the threads' counts of generator piece k added up
 * (into c's counts, after the rows of fill_scattered), each marked
 * generator's cell made into this thread's vertices (the piece's, in
 * generator order, from lo[k]) to count it, and the piece's row lengths
 * (in start) added up in off[k]. */
static void job_merge(void *arg, int w)
{
    crew *K = arg;
    cvt_cells *c = K->c, *own = &c->work[w];
    const cvt_dt *dt = K->dt;
    const size_t n = dt->n_points;
    unsigned char *cnt = (unsigned char *)(c->tstart + 2 * n + 1);
    const unsigned char *part[CVT_POOL_MAX];
    for (int q = 0; q < K->threads; q++) part[q] = (const unsigned char *)c->work[q].tstart;
    size_t cur = 0, made = 0;
    cvt_status st = CVT_OK;
    /* as in job_cells: the caller's thread makes what the others' rooms
     * might not hold */
    for (size_t k; st == CVT_OK && (w == 0 || cur + K->room <= own->cap_v) &&
                   (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        const size_t i0 = k << K->shift, i1 = i0 + K->piece < n ? i0 + K->piece : n;
        K->who[k] = (size_t)w, K->lo[k] = cur;
        size_t sum = 0;
        for (size_t i = i0; i < i1 && st == CVT_OK; i++) {
            /* marked by one thread (MARKED) or counted past a byte */
            unsigned s = 0;
            for (int q = 0; q < K->threads; q++) s += part[q][i];
            size_t len = s;
            if (s >= MARKED) {
                size_t from = cur;
                st = put_cell_slow(dt, K->dom, c, own, K->tol, (cvt_idx)i, &cur, &made);
                len = cur - from, s = MARKED;
            }
            cnt[i] = (unsigned char)s;
            c->start[i] = (cvt_idx)len;
            sum += len;
        }
        K->off[k] = sum;
    }
    if (st != CVT_OK) cvt_pieces_fail(&K->P, st);
    K->made[w] = made;
}

/* ... then the rows' starts of generator piece k from its own (off[k]),
 * with each generator's record as in fill_scattered (row start, first
 * triangle, none for a marked one), and the marked cells copied to their
 * rows; the counts become the short rows' flags. */
static void job_starts(void *arg, int w)
{
    (void)w;
    crew *K = arg;
    cvt_cells *c = K->c;
    const cvt_dt *dt = K->dt;
    const size_t n = dt->n_points;
    cvt_idx *start = c->start, *rec = c->tstart;
    unsigned char *cnt = (unsigned char *)(c->tstart + 2 * n + 1);
    for (size_t k; (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        const size_t i0 = k << K->shift, i1 = i0 + K->piece < n ? i0 + K->piece : n;
        const cvt_cells *f = &c->work[K->who[k]];
        size_t pos = K->off[k], p = K->lo[k];
        for (size_t i = i0; i < i1; i++) {
            size_t m = start[i];
            int mk = cnt[i] == MARKED;
            start[i] = (cvt_idx)pos;
            rec[2 * i] = (cvt_idx)pos, rec[2 * i + 1] = mk ? CVT_NONE : dt->vert_tri[i];
            if (mk) {
                memcpy(c->vx + pos, f->vx + p, m * sizeof *c->vx);
                memcpy(c->vy + pos, f->vy + p, m * sizeof *c->vy);
                p += m;
            }
            cnt[i] = 0;
            pos += m;
        }
    }
}

/* ... then the other cells of insertion-order piece k, each made into its
 * row (fill_scattered's loop); a short one noted in its record and flag,
 * counted in shorts[w]. */
static void job_rows(void *arg, int w)
{
    enum { AHEAD = 16, NEAR = 6 };
    crew *K = arg;
    cvt_cells *c = K->c, *own = &c->work[w];
    const cvt_dt *dt = K->dt;
    const size_t n = dt->n_points;
    const double tol = K->tol, *cc = c->cc;
    cvt_idx *rec = c->tstart;
    unsigned char *cnt = (unsigned char *)(c->tstart + 2 * n + 1);
    const cvt_idx *ord = dt->order;
    double *vx = c->vx, *vy = c->vy;
    size_t shorts = 0, made = 0;
    cvt_status st = CVT_OK;
    for (size_t k; st == CVT_OK && (k = cvt_pieces_next(&K->P)) < K->P.count;) {
        const size_t k0 = k << K->shift, k1 = k0 + K->piece < n ? k0 + K->piece : n;
        for (size_t q = k0; q < k1; q++) {
            if (q + AHEAD < k1) __builtin_prefetch(rec + 2 * (size_t)ord[q + AHEAD]);
            if (q + NEAR < k1) {
                const cvt_idx *r = rec + 2 * (size_t)ord[q + NEAR];
                if (r[1] != CVT_NONE) {
                    __builtin_prefetch(dt->tri_v + 3 * (size_t)r[1]);
                    __builtin_prefetch(dt->tri_adj + 3 * (size_t)r[1]);
                }
                __builtin_prefetch(vx + r[0], 1);
                __builtin_prefetch(vy + r[0], 1);
            }
            cvt_idx i = ord[q];
            const cvt_idx *r = rec + 2 * (size_t)i;
            if (r[1] == CVT_NONE) continue; /* a duplicate, or marked */
            size_t row = r[0], room = r[2] - row;
            if (walk_row(dt, cc, tol, i, r[1], room, vx + row, vy + row)) continue;
            size_t nk = 0;
            st = put_cell_slow(dt, K->dom, c, own, tol, i, &nk, &made);
            if (st != CVT_OK) break;
            if (nk > room) {
                st = cvt_internal_error(__FILE__, __LINE__, "nk <= room");
                break;
            }
            memcpy(vx + row, own->vx, nk * sizeof *vx);
            memcpy(vy + row, own->vy, nk * sizeof *vy);
            if (nk < room) rec[2 * (size_t)i + 1] = (cvt_idx)nk, cnt[i] = 1, shorts++;
        }
    }
    if (st != CVT_OK) cvt_pieces_fail(&K->P, st);
    K->made[w] = made, K->shorts[w] = shorts;
}

/* The cells on c's threads (build_l2 has sized cc, cc_in and the edges). */
static cvt_status build_threaded(crew *K)
{
    cvt_cells *c = K->c;
    const size_t n = K->dt->n_points, nt = K->dt->n_tri;
    CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, WALK_PIECES, job_walk, K));
    walk_part all = K->walks[0];
    for (int k = 1; k < WALK_PIECES; k++) {
        const walk_part *p = &K->walks[k];
        all.walk += p->walk;
        all.x0 = p->x0 < all.x0 ? p->x0 : all.x0, all.x1 = p->x1 > all.x1 ? p->x1 : all.x1;
        all.y0 = p->y0 < all.y0 ? p->y0 : all.y0, all.y1 = p->y1 > all.y1 ? p->y1 : all.y1;
    }
    K->scattered = !coherent_walk(all, n);
    const size_t pieces = (n + K->piece - 1) >> K->shift, blocks = (nt + CC_BLOCK - 1) >> CC_SHIFT;
    if (4 * pieces > c->cap_parts) CVT_TRY(CVT_GROW(c->alloc, c->parts, c->cap_parts, 4 * pieces));
    K->who = c->parts, K->lo = K->who + pieces, K->hi = K->lo + pieces, K->off = K->hi + pieces;
    c->n_clipped = 0;
    if (K->scattered) {
        /* c's records and counts as in fill_scattered, each thread's own
         * counts in its tstart */
        const size_t cw = (n + sizeof(cvt_idx) - 1) / sizeof(cvt_idx);
        if (2 * n + 1 + cw > c->cap_ts)
            CVT_TRY(cvt_grow(c->alloc, (void **)&c->tstart, &c->cap_ts, 2 * n + 1 + cw, sizeof(cvt_idx)));
        for (int w = 0; w < K->threads; w++) {
            cvt_cells *own = &c->work[w];
            if (cw > own->cap_ts)
                CVT_TRY(cvt_grow(own->alloc, (void **)&own->tstart, &own->cap_ts, cw, sizeof(cvt_idx)));
        }
        CVT_TRY(cvt_cells_thread_room(c, &c->work[0], 6 * n + 64));
        for (int w = 1; w < K->threads; w++)
            CVT_TRY(cvt_cells_share_room(c, &c->work[w], 6 * n + 64, K->room));
        CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, blocks, job_count, K));
        CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_merge, K));
        for (int w = 0; w < K->threads; w++) c->n_clipped += K->made[w];
        size_t total = 0;
        for (size_t k = 0; k < pieces; k++) {
            size_t m = K->off[k];
            K->off[k] = total, total += m;
        }
        CVT_TRY(cvt_cells_output_room(c, total, 6 * n + 64));
        CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_starts, K));
        c->start[n] = (cvt_idx)total, c->tstart[2 * n] = (cvt_idx)total;
        CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_rows, K));
        size_t shorts = 0;
        for (int w = 0; w < K->threads; w++) c->n_clipped += K->made[w], shorts += K->shorts[w];
        if (shorts) close_rows(c, n);
        return cvt_cells_even_scratch(c);
    }
    CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, blocks, job_cc, K));
    CVT_TRY(cvt_cells_thread_room(c, c, 6 * n + 64));
    for (int w = 1; w < K->threads; w++)
        CVT_TRY(cvt_cells_share_room(c, &c->work[w], 6 * n + 64, K->room));
    CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_cells, K));
    CVT_TRY(cvt_cells_even_scratch(c));
    for (int w = 0; w < K->threads; w++) c->n_clipped += K->made[w];
    size_t total = 0;
    for (size_t k = 0; k < pieces; k++) K->off[k] = total, total += K->hi[k] - K->lo[k];
    /* thread 0's pieces, from the front, are in place already (and kept
     * when the output grows) */
    CVT_TRY(cvt_cells_output_room(c, total, 6 * n + 64));
    CVT_TRY(cvt_pool_run_pieces(K->c->pool, &K->P, pieces, job_join, K));
    c->start[n] = (cvt_idx)total;
    return CVT_OK;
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
    c->n_clipped = 0;
    if (c->threads > 1 && c->pool && n >= MIN_THREADED) {
        crew K;
        memset(&K, 0, sizeof K);
        K.c = c, K.dt = dt, K.dom = dom, K.tol = tol, K.nd = nd;
        K.threads = c->threads, K.shift = cvt_pieces_shift(n), K.piece = (size_t)1 << K.shift;
        K.room = 12 * K.piece + 64; /* about 6 vertices a cell */
        return build_threaded(&K);
    }
    if (!coherent(dt->xy, n)) return fill_scattered(dt, dom, c, tol, nd);
    circumcentres(dt, c, nd, tol, 0, nt);
    return fill_direct(dt, dom, c, tol);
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
