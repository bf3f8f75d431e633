/* cvt_moments.cl: per-cell mass, first moments and energies, the OpenCL
 * twin of the serial path in src/cvt_integrate.c (same fan triangles, same
 * quadrature points; the sums are arranged for fewer operations, so results
 * agree to rounding, about 1e-15 relative, not bit for bit).
 *
 * A block of CVT_CL_W cells (lane j: cell cell[j]) walks its cells' fan
 * triangles (g, v_k, v_k+1) in step, with vertices taken relative to the
 * generator.  A lane whose cell has fewer vertices than the block's largest
 * integrates the triangle (0, 0, 0) on its extra steps, which adds +-0
 * exactly: the sums are those of the cell alone.  Each work-item orders its
 * cells by vertex count first, so this padding is rare.  Explicit vectors
 * matter: PoCL does not vectorise a one-cell-per-work-item kernel (docs:
 * POCL.md).
 *
 * Quadrature: CVT_Q_N points with barycentric weights cvt_q1, cvt_q2 on
 * v_k and v_k+1 (the generator's weight drops out in relative coordinates)
 * and weights cvt_qw summing to 1.
 */

static realv rho_v(realv x, realv y)
{
#ifdef CVT_RHO_SCALAR
    double xs[CVT_CL_W], ys[CVT_CL_W], r[CVT_CL_W];
    VSTORE(x, xs);
    VSTORE(y, ys);
    for (int j = 0; j < CVT_CL_W; j++) r[j] = cvt_rho(xs[j], ys[j]);
    return VLOAD(r);
#else
    return cvt_rho(x, y);
#endif
}

/* The rule's sums over one triangle (0, a, c) in relative coordinates:
 * with p_q = l1_q a + l2_q c and r_q = rho(g + p_q),
 *   m = sum w r,  x = sum w r px,  y = sum w r py,
 *   xx = sum w r px^2,  yy = sum w r py^2.
 * Five sums a point instead of six (the moments come from wx, wy directly),
 * and the point loop unrolled (CVT_Q_N and the weights are compile-time
 * constants): on AVX2 the kernel is bound by instructions and register
 * spills, so fewer live vectors is faster (one chain of sums beat two
 * interleaved ones by 3%; bench_centroids).  rmin tracks the smallest
 * density value met. */
typedef struct sums { realv m, x, y, xx, yy; } sums;

static sums tri_sums(realv gx, realv gy, realv ax, realv ay, realv cx,
                     realv cy, realv *rmin)
{
    sums u = {0.0, 0.0, 0.0, 0.0, 0.0};
    realv rlo = *rmin;
#pragma unroll
    for (int q = 0; q < CVT_Q_N; q++) {
        realv px = cvt_q1[q] * ax + cvt_q2[q] * cx;
        realv py = cvt_q1[q] * ay + cvt_q2[q] * cy;
        realv r = rho_v(gx + px, gy + py);
        rlo = select(rlo, r, isless(r, rlo)); /* NaN shows in the sums */
        realv wr = cvt_qw[q] * r, wx = wr * px, wy = wr * py;
        u.m += wr;
        u.x += wx;
        u.y += wy;
        u.xx += wx * px;
        u.yy += wy * py;
    }
    *rmin = rlo;
    return u;
}

/* rho * |y - g|_inf^2 over the triangle (0, a, c) (relative coordinates),
 * which lies in one of the four wedges cut by the diagonals through g, so
 * that the weight is px^2 or py^2 all over it: its centroid says which. */
static realv wedge_linf(realv gx, realv gy, realv ax, realv ay, realv cx,
                        realv cy, realv *rmin)
{
    realv area = 0.5 * (ax * cy - ay * cx);
    sums u = tri_sums(gx, gy, ax, ay, cx, cy, rmin);
    maskv xw = isgreaterequal(fabs(ax + cx), fabs(ay + cy));
    return area * select(u.yy, u.xx, xw);
}

/* Where the edge a -> b crosses the line u = 0 (u = x - y or x + y, values
 * ua, ub at the ends), as a parameter in (0, 1); 0 when it does not cross. */
static realv crossing(realv ua, realv ub)
{
    maskv cross = isless(ua * ub, (realv)0.0);
    realv den = select((realv)1.0, ua - ub, cross);
    return select((realv)0.0, ua / den, cross);
}

/* Accumulates one fan triangle (g, g + a, g + b): mass, first moment
 * relative to g and the L2 energy about g, and with want_linf the L-inf
 * energy, as the serial path does it: a triangle that no diagonal x = +-y
 * through g cuts lies in one sector and takes its energy from its own sums;
 * a cut one is split at the crossings of edge a-b with the diagonals (at
 * most one each) into wedge triangles integrated anew.  Lanes step
 * together, so the wedges are integrated when some lane is cut (the piece
 * before the first crossing only when some lane has two crossings), and
 * every lane takes exactly what its own triangle needs (the others' terms
 * are masked to +0), so a cell's sums do not depend on the other cells of
 * its block.  A fan triangle then costs one triangle integration, plus two
 * when some lane of its block is cut (three with two crossings), instead
 * of four always: L-inf cells of the cross field, 14 vertices, 1231 -> 665
 * ns a cell (1 unit, 1e6 cells). */
static void fan(realv gx, realv gy, realv ax, realv ay, realv bx, realv by,
                realv *m, realv *sx, realv *sy, realv *s2, realv *einf,
                realv *rmin, int want_linf)
{
    realv area = 0.5 * (ax * by - ay * bx);
    sums u = tri_sums(gx, gy, ax, ay, bx, by, rmin);
    *m += area * u.m;
    *sx += area * u.x;
    *sy += area * u.y;
    *s2 += area * (u.xx + u.yy);
    if (!want_linf) return;
    realv t1 = crossing(ax - ay, bx - by);
    realv t2 = crossing(ax + ay, bx + by);
    realv lo = fmin(t1, t2), hi = fmax(t1, t2);
    maskv cut = isgreater(hi, (realv)0.0);
    maskv xw = isgreaterequal(fabs(ax + bx), fabs(ay + by));
    *einf += select(area * select(u.yy, u.xx, xw), (realv)0.0, cut);
    if (!any(cut)) return;
    realv dx = bx - ax, dy = by - ay;
    realv p1x = ax + lo * dx, p1y = ay + lo * dy;
    realv p2x = ax + hi * dx, p2y = ay + hi * dy;
    maskv two = isgreater(lo, (realv)0.0);
    if (any(two))
        *einf += select((realv)0.0,
                        wedge_linf(gx, gy, ax, ay, p1x, p1y, rmin), two);
    *einf += select((realv)0.0,
                    wedge_linf(gx, gy, p1x, p1y, p2x, p2y, rmin), cut);
    *einf += select((realv)0.0, wedge_linf(gx, gy, p2x, p2y, bx, by, rmin),
                    cut);
}

/* Lane j of the result is p[i.sj]: a gather written out, since OpenCL C
 * has none (a loop over a private index array ends up in memory). */
#if CVT_CL_W == 8
typedef uint8 uintv;
#define GATHER(p, i)                                                          \
    ((realv)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3],              \
             (p)[(i).s4], (p)[(i).s5], (p)[(i).s6], (p)[(i).s7]))
#elif CVT_CL_W == 4
typedef uint4 uintv;
#define GATHER(p, i) ((realv)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3]))
#elif CVT_CL_W == 2
typedef uint2 uintv;
#define GATHER(p, i) ((realv)((p)[(i).s0], (p)[(i).s1]))
#else
#error "CVT_CL_W must be 2, 4 or 8"
#endif

/* The cells of one block: lane j integrates cell cell[j] (CVT_CL_NO_CELL
 * for a padding lane, which borrows lane 0's generator so that every value
 * stays finite; lane 0 always holds a cell). */
static void block_moments(__global const uint *start, __global const double *vx,
                          __global const double *vy, __global const double *gen,
                          const uint *cell, __global double *mass,
                          __global double *mx, __global double *my,
                          __global double *e2, __global double *einf,
                          __global uint *bad_cell, int want_linf)
{
    uint firsts[CVT_CL_W], counts[CVT_CL_W];
    double gxs[CVT_CL_W], gys[CVT_CL_W];
    uint c0 = cell[0], maxv = 0;
    for (int j = 0; j < CVT_CL_W; j++) {
        uint c = cell[j];
        uint cc = c == CVT_CL_NO_CELL ? c0 : c;
        uint s = start[cc];
        uint n = c == CVT_CL_NO_CELL ? 0u : start[cc + 1] - s;
        firsts[j] = n ? s : 0u; /* an empty cell's s may be one past the end */
        counts[j] = n;
        gxs[j] = gen[2 * cc];
        gys[j] = gen[2 * cc + 1];
        maxv = max(maxv, n);
    }
    realv gx = VLOAD(gxs), gy = VLOAD(gys);
    uintv first = CVT_CAT(vload, CVT_CL_W)(0, firsts);
    uintv count = CVT_CAT(vload, CVT_CL_W)(0, counts);
    maskv live = CVT_CAT(convert_long, CVT_CL_W)(count != (uintv)0) ;
    live = live != (maskv)0; /* 0 / -1 per lane, as select wants */

    realv m = 0.0, sx = 0.0, sy = 0.0, s2 = 0.0, sinf = 0.0;
    realv rmin = INFINITY;
    realv ax = select((realv)0.0, GATHER(vx, first) - gx, live);
    realv ay = select((realv)0.0, GATHER(vy, first) - gy, live);
    for (uint k = 0; k < maxv; k++) {
        uintv nx = (uintv)(k + 1);
        uintv idx = first + select((uintv)0, nx, nx < count);
        /* past its last triangle a lane integrates (0, 0, 0): area +-0
         * exactly, so padding leaves every sum's bits as they are */
        maskv on = CVT_CAT(convert_long, CVT_CL_W)((uintv)k < count);
        on = on != (maskv)0;
        ax = select((realv)0.0, ax, on);
        ay = select((realv)0.0, ay, on);
        realv bx = select((realv)0.0, GATHER(vx, idx) - gx, on);
        realv by = select((realv)0.0, GATHER(vy, idx) - gy, on);
        fan(gx, gy, ax, ay, bx, by, &m, &sx, &sy, &s2, &sinf, &rmin,
            want_linf);
        ax = bx;
        ay = by;
    }

    double om[CVT_CL_W], ox[CVT_CL_W], oy[CVT_CL_W], o2[CVT_CL_W],
        oi[CVT_CL_W];
    VSTORE(m, om);
    VSTORE(gx * m + sx, ox);
    VSTORE(gy * m + sy, oy);
    VSTORE(s2, o2);
    VSTORE(sinf, oi);
    for (int j = 0; j < CVT_CL_W; j++) {
        uint c = cell[j];
        if (c == CVT_CL_NO_CELL) continue;
        mass[c] = om[j];
        mx[c] = ox[j];
        my[c] = oy[j];
        e2[c] = o2[j];
        if (want_linf) einf[c] = oi[j];
    }

    /* A negative value shows in rmin; NaN and infinity reach the sums. */
    maskv bad = isless(rmin, (realv)0.0) | ~isfinite(m) | ~isfinite(s2);
    if (want_linf) bad |= ~isfinite(sinf);
    if (any(bad & live)) {
        long bl[CVT_CL_W];
        CVT_CAT(vstore, CVT_CL_W)(bad & live, 0, bl);
        for (int j = 0; j < CVT_CL_W; j++)
            if (bl[j]) atomic_min(bad_cell, cell[j]);
    }
}

/* One work-item takes the CVT_CL_GROUP consecutive cells from
 * CVT_CL_GROUP * id (fewer at the end), orders them by vertex count (a
 * stable counting sort, counts of CVT_CL_KEYS - 1 and more sharing the last
 * key) when `sort` is set, and integrates them in blocks of CVT_CL_W lanes
 * in that order, so that the lanes of a block mostly have as many fan
 * triangles.  The order never changes a cell's sums, only the padding;
 * being a function of the cells alone, it is also the same on any number
 * of compute units. */
__kernel void cvt_moments(__global const uint *start,
                          __global const double *vx,
                          __global const double *vy,
                          __global const double *gen,
                          __global double *mass, __global double *mx,
                          __global double *my, __global double *e2,
                          __global double *einf, __global uint *bad_cell,
                          uint n_cells, int want_linf, int sort)
{
    uint base = (uint)get_global_id(0) * CVT_CL_GROUP;
    if (base >= n_cells) return;
    uint len = min((uint)CVT_CL_GROUP, n_cells - base);
    uint order[CVT_CL_GROUP + CVT_CL_W];
    if (sort) {
        uchar key[CVT_CL_GROUP];
        uint pos[CVT_CL_KEYS];
        for (int k = 0; k < CVT_CL_KEYS; k++) pos[k] = 0;
        uint kmax = 0;
        for (uint i = 0; i < len; i++) {
            uint n = start[base + i + 1] - start[base + i];
            uint k = min(n, (uint)CVT_CL_KEYS - 1);
            key[i] = (uchar)k;
            pos[k]++;
            kmax = max(kmax, k);
        }
        uint sum = 0;
        for (uint k = 0; k <= kmax; k++) {
            uint h = pos[k];
            pos[k] = sum;
            sum += h;
        }
        for (uint i = 0; i < len; i++) order[pos[key[i]]++] = base + i;
    } else {
        for (uint i = 0; i < len; i++) order[i] = base + i;
    }
    for (uint i = len; i < len + CVT_CL_W; i++) order[i] = CVT_CL_NO_CELL;
    for (uint b = 0; b < len; b += CVT_CL_W)
        block_moments(start, vx, vy, gen, order + b, mass, mx, my, e2, einf,
                      bad_cell, want_linf);
}
