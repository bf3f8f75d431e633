/* test_integrate: the serial centroid path against independent oracles.
 *
 * Oracles used here, none of which shares code with cvt_integrate.c:
 * - exact monomial integrals over a triangle from the barycentric moments
 *   int l0^a l1^b l2^c = 2|T| a! b! c! / (a+b+c+2)!, applied to the
 *   multinomial expansion of x^i y^j (fans from the polygon's first vertex,
 *   not from g, with rho re-expanded about that vertex);
 * - Green's theorem (shoelace-type sums) about the polygon's first vertex
 *   for the area, first and second moments of polygons with uniform density;
 * - for the L-inf energy, Sutherland-Hodgman clipping of the cell into the
 *   four sectors |dx| >= |dy| (x-branch) and |dy| >= |dx| (y-branch) about g,
 *   each integrated exactly;
 * - closed forms for the square, the triangle with rho = x*y and the
 *   regular hexagon;
 * - for a non-polynomial rho, a brute-force composite quadrature (each fan
 *   triangle subdivided 4^4 times) built from the public rules.
 * Cells are written by hand as CSR arrays, independent of cvt_cells_build.
 */
#include "cvt_integrate.h"
#include "harness.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAXV 64
#define PI 3.14159265358979323846

/* ---- exact polynomial integrals ---- */

static double fact(int n)
{
    double f = 1;
    for (int k = 2; k <= n; k++) f *= k;
    return f;
}

/* int_T x^i y^j over the triangle (p0, p1, p2), signed by its orientation. */
static double tri_monomial(const double *p0, const double *p1,
                           const double *p2, int i, int j)
{
    const double A = 0.5 * ((p1[0] - p0[0]) * (p2[1] - p0[1]) -
                            (p2[0] - p0[0]) * (p1[1] - p0[1]));
    double s = 0;
    for (int a0 = 0; a0 <= i; a0++)
        for (int a1 = 0; a0 + a1 <= i; a1++) {
            const int a2 = i - a0 - a1;
            const double cx = fact(i) / (fact(a0) * fact(a1) * fact(a2)) *
                              pow(p0[0], a0) * pow(p1[0], a1) * pow(p2[0], a2);
            for (int b0 = 0; b0 <= j; b0++)
                for (int b1 = 0; b0 + b1 <= j; b1++) {
                    const int b2 = j - b0 - b1;
                    const double cy = fact(j) / (fact(b0) * fact(b1) * fact(b2)) *
                                      pow(p0[1], b0) * pow(p1[1], b1) *
                                      pow(p2[1], b2);
                    s += cx * cy * fact(a0 + b0) * fact(a1 + b1) *
                         fact(a2 + b2) / fact(i + j + 2);
                }
        }
    return 2 * A * s;
}

/* A polynomial density sum c_k x^i_k y^j_k, with the same text for cvt_density. */
typedef struct poly {
    const char *text;
    int n, deg;
    int i[16], j[16];
    double c[16];
} poly;

static double binom(int n, int k) { return fact(n) / (fact(k) * fact(n - k)); }

/* q(u, v) = p(ox + u, oy + v), expanded (degree <= 3). */
static poly poly_shift(const poly *p, double ox, double oy)
{
    double t[4][4] = {{0}};
    for (int k = 0; k < p->n; k++)
        for (int a = 0; a <= p->i[k]; a++)
            for (int b = 0; b <= p->j[k]; b++)
                t[a][b] += p->c[k] * binom(p->i[k], a) * binom(p->j[k], b) *
                           pow(ox, p->i[k] - a) * pow(oy, p->j[k] - b);
    poly q = {p->text, 0, p->deg, {0}, {0}, {0}};
    for (int a = 0; a < 4; a++)
        for (int b = 0; a + b < 4; b++)
            if (t[a][b] != 0) {
                q.i[q.n] = a;
                q.j[q.n] = b;
                q.c[q.n++] = t[a][b];
            }
    return q;
}

/* int_P rho(x, y) x^p y^q over the polygon P (xs, ys, n vertices), as the fan
 * of signed triangles from the origin. */
static double poly_moment(const double *xs, const double *ys, int n,
                          const poly *rho, int p, int q)
{
    const double o[2] = {0, 0};
    double s = 0;
    for (int k = 0; k < n; k++) {
        const double a[2] = {xs[k], ys[k]};
        const double b[2] = {xs[(k + 1) % n], ys[(k + 1) % n]};
        for (int t = 0; t < rho->n; t++)
            s += rho->c[t] * tri_monomial(o, a, b, rho->i[t] + p, rho->j[t] + q);
    }
    return s;
}

typedef struct exact_cell { double mass, mx, my, e2, einf; } exact_cell;

/* Keeps the part of polygon (x, y, *n) where nx*(x - gx) + ny*(y - gy) >= 0. */
static void clip_halfplane(double *x, double *y, int *n, double gx, double gy,
                           double nx, double ny)
{
    double ox[2 * MAXV], oy[2 * MAXV];
    int m = 0;
    for (int k = 0; k < *n; k++) {
        const int k1 = (k + 1) % *n;
        const double dk = nx * (x[k] - gx) + ny * (y[k] - gy);
        const double d1 = nx * (x[k1] - gx) + ny * (y[k1] - gy);
        if (dk >= 0) {
            ox[m] = x[k];
            oy[m++] = y[k];
        }
        if ((dk >= 0) != (d1 >= 0)) {
            const double t = dk / (dk - d1);
            ox[m] = x[k] + t * (x[k1] - x[k]);
            oy[m++] = y[k] + t * (y[k1] - y[k]);
        }
    }
    memcpy(x, ox, sizeof(double) * (size_t)m);
    memcpy(y, oy, sizeof(double) * (size_t)m);
    *n = m;
}

/* Exact mass, first moments, e2 and einf of rho over polygon (xs, ys, n)
 * about g.  Everything is computed relative to the polygon's first vertex o
 * (rho re-expanded about o), so the oracle itself cancels little. */
static exact_cell exact(const double *xs, const double *ys, int n,
                        const poly *rho_abs, double gx_abs, double gy_abs)
{
    const double ox = xs[0], oy = ys[0];
    double us[MAXV], vs[MAXV];
    for (int k = 0; k < n; k++) {
        us[k] = xs[k] - ox;
        vs[k] = ys[k] - oy;
    }
    const poly q = poly_shift(rho_abs, ox, oy);
    const poly *rho = &q;
    const double gx = gx_abs - ox, gy = gy_abs - oy;
    exact_cell e;
    e.mass = poly_moment(us, vs, n, rho, 0, 0);
    const double mu = poly_moment(us, vs, n, rho, 1, 0);
    const double mv = poly_moment(us, vs, n, rho, 0, 1);
    e.mx = mu + ox * e.mass;
    e.my = mv + oy * e.mass;
    const double ixx = poly_moment(us, vs, n, rho, 2, 0);
    const double iyy = poly_moment(us, vs, n, rho, 0, 2);
    e.e2 = ixx + iyy - 2 * gx * mu - 2 * gy * mv + (gx * gx + gy * gy) * e.mass;
    /* sectors: right, top, left, bottom; half-plane normals per sector */
    static const double nrm[4][2][2] = {{{1, -1}, {1, 1}},
                                        {{-1, 1}, {1, 1}},
                                        {{-1, 1}, {-1, -1}},
                                        {{1, -1}, {-1, -1}}};
    e.einf = 0;
    for (int s = 0; s < 4; s++) {
        double x[4 * MAXV], y[4 * MAXV];
        int m = n;
        memcpy(x, us, sizeof(double) * (size_t)n);
        memcpy(y, vs, sizeof(double) * (size_t)n);
        clip_halfplane(x, y, &m, gx, gy, nrm[s][0][0], nrm[s][0][1]);
        clip_halfplane(x, y, &m, gx, gy, nrm[s][1][0], nrm[s][1][1]);
        if (m < 3) continue;
        const int xb = (s % 2 == 0);
        const double g = xb ? gx : gy;
        const double i2 = poly_moment(x, y, m, rho, xb ? 2 : 0, xb ? 0 : 2);
        const double i1 = poly_moment(x, y, m, rho, xb ? 1 : 0, xb ? 0 : 1);
        const double i0 = poly_moment(x, y, m, rho, 0, 0);
        e.einf += i2 - 2 * g * i1 + g * g * i0;
    }
    return e;
}

/* ---- uniform density: Green's theorem ---- */

static exact_cell green(const double *xa, const double *ya, int n,
                        double gxa, double gya)
{
    /* relative to the first vertex o, not to g (the module works about g) */
    const double ox = xa[0], oy = ya[0], gx = gxa - ox, gy = gya - oy;
    double A = 0, Mx = 0, My = 0, Ixx = 0, Iyy = 0;
    for (int k = 0; k < n; k++) {
        const int k1 = (k + 1) % n;
        const double x0 = xa[k] - ox, y0 = ya[k] - oy;
        const double x1 = xa[k1] - ox, y1 = ya[k1] - oy;
        const double c = x0 * y1 - x1 * y0;
        A += c;
        Mx += c * (x0 + x1);
        My += c * (y0 + y1);
        Ixx += c * (x0 * x0 + x0 * x1 + x1 * x1);
        Iyy += c * (y0 * y0 + y0 * y1 + y1 * y1);
    }
    exact_cell e;
    e.mass = A / 2;
    e.mx = Mx / 6 + ox * e.mass;
    e.my = My / 6 + oy * e.mass;
    e.e2 = (Ixx + Iyy) / 12 - 2 * gx * (Mx / 6) - 2 * gy * (My / 6) +
           (gx * gx + gy * gy) * e.mass;
    e.einf = NAN;
    return e;
}

/* ---- building cells by hand ---- */

typedef struct fixture {
    cvt_cells cells;
    cvt_idx start[4096 + 1];
    double vx[4096 * 16], vy[4096 * 16];
    double gen[2 * 4096];
} fixture;

static fixture F; /* large; static so tests do not need heap set-up */

static void fx_reset(void)
{
    memset(&F.cells, 0, sizeof F.cells);
    F.cells.start = F.start;
    F.cells.vx = F.vx;
    F.cells.vy = F.vy;
    F.start[0] = 0;
}

static void fx_add(const double *x, const double *y, int n, double gx,
                   double gy)
{
    size_t i = F.cells.n++;
    cvt_idx s = F.start[i];
    for (int k = 0; k < n; k++) {
        F.vx[s + k] = x[k];
        F.vy[s + k] = y[k];
    }
    F.start[i + 1] = s + (cvt_idx)n;
    F.gen[2 * i] = gx;
    F.gen[2 * i + 1] = gy;
}

static cvt_density *density(const char *text, cvt_field_kind kind)
{
    cvt_density *d = NULL;
    cvt_density_error err;
    cvt_status s = cvt_density_new(text, kind, NULL, &d, &err);
    CHECK_MSG(s == CVT_OK, "cvt_density_new(\"%s\"): %s", text, err.message);
    return s == CVT_OK ? d : NULL;
}

/* Random polygon, star-shaped about (cx, cy): 3 to 11 vertices at
 * increasing (jittered) angles with radii in [rmin, 1] * R.  With rmin = 1
 * the vertices lie on a circle, so the polygon is convex. */
static int random_star(cvt_rng *r, double cx, double cy, double R, double rmin,
                       double *x, double *y)
{
    const int n = 3 + (int)(cvt_rng_uniform(r) * 9);
    const double th0 = 2 * PI * cvt_rng_uniform(r);
    for (int k = 0; k < n; k++) {
        const double th = th0 + 2 * PI * (k + 0.8 * cvt_rng_uniform(r)) / n;
        const double rad = R * (rmin + (1 - rmin) * cvt_rng_uniform(r));
        x[k] = cx + rad * cos(th);
        y[k] = cy + rad * sin(th);
    }
    return n;
}

/* ---- the rules ---- */

static void test_rules_monomials(void)
{
    size_t nd;
    const int *deg = cvt_quadrature_degrees(&nd);
    CHECK(nd >= 6);
    cvt_rng rng;
    cvt_rng_seed(&rng, 1);
    int has[16] = {0};
    for (size_t r = 0; r < nd; r++) {
        const int d = deg[r];
        if (d < 16) has[d] = 1;
        if (r > 0) CHECK(deg[r] > deg[r - 1]);
        size_t np;
        const double *b, *w;
        CHECK_OK(cvt_quadrature_rule(d, &np, &b, &w));
        double sw = 0;
        for (size_t k = 0; k < np; k++) {
            CHECK(w[k] > 0);
            sw += w[k];
            CHECK(b[3 * k] > 0 && b[3 * k + 1] > 0 && b[3 * k + 2] > 0);
            CHECK_NEAR(b[3 * k] + b[3 * k + 1] + b[3 * k + 2], 1.0, 4e-16);
        }
        CHECK_NEAR(sw, 1.0, 1e-15);
        /* full symmetry: every permutation of every point is a point */
        for (size_t k = 0; k < np; k++) {
            static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                           {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
            for (int p = 0; p < 6; p++) {
                int found = 0;
                for (size_t m = 0; m < np && !found; m++)
                    found = fabs(b[3 * m] - b[3 * k + perm[p][0]]) < 1e-15 &&
                            fabs(b[3 * m + 1] - b[3 * k + perm[p][1]]) < 1e-15 &&
                            fabs(w[m] - w[k]) < 1e-16;
                CHECK_MSG(found, "degree %d point %zu perm %d", d, k, p);
            }
        }
        /* monomials on the reference triangle and on random triangles */
        int tight = 0;
        for (int t = 0; t < 21; t++) {
            double P[3][2] = {{0, 0}, {1, 0}, {0, 1}};
            if (t > 0)
                for (int v = 0; v < 3; v++)
                    for (int c = 0; c < 2; c++)
                        P[v][c] = 0.1 + cvt_rng_uniform(&rng);
            const double A = 0.5 * ((P[1][0] - P[0][0]) * (P[2][1] - P[0][1]) -
                                    (P[2][0] - P[0][0]) * (P[1][1] - P[0][1]));
            for (int i = 0; i <= d + 1; i++)
                for (int j = 0; i + j <= d + 1; j++) {
                    double q = 0;
                    for (size_t k = 0; k < np; k++) {
                        const double x = b[3 * k] * P[0][0] + b[3 * k + 1] * P[1][0] +
                                         b[3 * k + 2] * P[2][0];
                        const double y = b[3 * k] * P[0][1] + b[3 * k + 1] * P[1][1] +
                                         b[3 * k + 2] * P[2][1];
                        q += w[k] * pow(x, i) * pow(y, j);
                    }
                    q *= A;
                    double ex = t == 0 ? fact(i) * fact(j) / fact(i + j + 2)
                                       : tri_monomial(P[0], P[1], P[2], i, j);
                    if (i + j <= d)
                        CHECK_MSG(fabs(q - ex) <= 1e-13 * fabs(ex),
                                  "degree %d, x^%d y^%d, triangle %d: %.17g vs %.17g",
                                  d, i, j, t, q, ex);
                    else if (fabs(q - ex) > 1e-9 * fabs(ex))
                        tight = 1;
                }
        }
        CHECK_MSG(tight, "rule %d is exact beyond its stated degree", d);
    }
    /* the rules the CLI offers: degrees 1, 2, 3 or 4, 5, 7, 8 and more */
    CHECK(has[1] && has[2] && (has[3] || has[4]) && has[5] && has[7] && has[8]);
    /* unlisted degrees up to the highest map to the next rule */
    size_t np3, np4;
    const double *b3, *w3, *b4, *w4;
    CHECK_OK(cvt_quadrature_rule(3, &np3, &b3, &w3));
    CHECK_OK(cvt_quadrature_rule(4, &np4, &b4, &w4));
    CHECK(np3 <= np4);
    size_t npx;
    const double *bx, *wx;
    CHECK(cvt_quadrature_rule(0, &npx, &bx, &wx) == CVT_ERR_INPUT);
    CHECK(cvt_quadrature_rule(-3, &npx, &bx, &wx) == CVT_ERR_INPUT);
    CHECK(cvt_quadrature_rule(deg[nd - 1] + 1, &npx, &bx, &wx) == CVT_ERR_INPUT);
}

/* ---- closed-form shapes ---- */

static void test_square_uniform(void)
{
    cvt_density *u = density("uniform", CVT_FIELD_DENSITY);
    if (!u) return;
    CHECK(cvt_density_is_uniform(u));
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    /* squares of side s centred at c, generator at the centre */
    const double side[3] = {1.0, 3.0, 1.0 / 1024}; /* vertices exact */
    for (int t = 0; t < 3; t++) {
        const double s = side[t], cx = 0.25 + t, cy = -0.5 * t;
        const double x[4] = {cx - s / 2, cx + s / 2, cx + s / 2, cx - s / 2};
        const double y[4] = {cy - s / 2, cy - s / 2, cy + s / 2, cy + s / 2};
        fx_reset();
        fx_add(x, y, 4, cx, cy);
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, u, 5, 1, &m));
        CHECK(m.n == 1);
        CHECK_REL(m.mass[0], s * s, 1e-14);
        CHECK_REL(m.mx[0] / m.mass[0], cx, 1e-14);
        CHECK_REL(m.my[0] / m.mass[0] + 1, cy + 1, 1e-14);
        CHECK_REL(m.e2[0], pow(s, 4) / 6, 1e-13);
        /* int over [-h,h]^2 of max(|x|,|y|)^2 = 4 int_0^h 2x * x^2 dx = 2h^4 */
        CHECK_REL(m.einf[0], pow(s, 4) / 8, 1e-13);
    }
    cvt_moments_free(&m);
    cvt_density_delete(u);
}

static void test_square_linear_density(void)
{
    /* unit square, rho = 1 + x: mass 3/2, int x rho = 1/2 + 1/3,
     * int y rho = 3/4; e2 about g by monomials of the square:
     * int x^a y^b = 1/((a+1)(b+1)). */
    cvt_density *d = density("1 + x", CVT_FIELD_DENSITY);
    if (!d) return;
    CHECK(!cvt_density_is_uniform(d));
    const double x[4] = {0, 1, 1, 0}, y[4] = {0, 0, 1, 1};
    const double gx = 0.3, gy = 0.65;
#define SQ(a, b) (1.0 / (((a) + 1) * ((b) + 1)))
    /* int (1+x) (x^2 + y^2) and int (1+x) x, y */
    const double i2 = SQ(2, 0) + SQ(3, 0) + SQ(0, 2) + SQ(1, 2);
    const double e2 = i2 - 2 * gx * (5.0 / 6) - 2 * gy * 0.75 +
                      (gx * gx + gy * gy) * 1.5;
#undef SQ
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    size_t nd;
    const int *deg = cvt_quadrature_degrees(&nd);
    for (size_t r = 0; r < nd; r++) {
        fx_reset();
        fx_add(x, y, 4, gx, gy);
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, deg[r], 1, &m));
        CHECK_REL(m.mass[0], 1.5, 1e-14);
        if (deg[r] >= 2) {
            CHECK_REL(m.mx[0], 5.0 / 6, 1e-14);
            CHECK_REL(m.my[0], 0.75, 1e-14);
            CHECK_REL(m.mx[0] / m.mass[0], 5.0 / 9, 1e-14);
        }
        if (deg[r] >= 3) {
            CHECK_REL(m.e2[0], e2, 1e-13);
            poly p = {"1 + x", 2, 1, {0, 1}, {0, 0}, {1, 1}};
            exact_cell ex = exact(x, y, 4, &p, gx, gy);
            CHECK_REL(m.einf[0], ex.einf, 1e-13);
        }
    }
    cvt_moments_free(&m);
    cvt_density_delete(d);
}

static void test_triangle_xy_density(void)
{
    /* T = (0,0),(1,0),(0,1), rho = x y: mass = 1!1!/4! = 1/24,
     * int x^2 y = 2!1!/5! = 1/60, so the centroid is (2/5, 2/5);
     * int (x^3 y + x y^3) = 2 * 3!1!/6! = 1/60. */
    cvt_density *d = density("x*y", CVT_FIELD_DENSITY);
    if (!d) return;
    const double x[3] = {0, 1, 0}, y[3] = {0, 0, 1};
    const double gx = 0.25, gy = 0.3;
    const double e2 = 1.0 / 60 - 2 * gx / 60 - 2 * gy / 60 +
                      (gx * gx + gy * gy) / 24;
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    size_t nd;
    const int *deg = cvt_quadrature_degrees(&nd);
    const int degs[] = {3, 4, 5, 8, deg[nd - 1]};
    for (int r = 0; r < 5; r++) {
        fx_reset();
        fx_add(x, y, 3, gx, gy);
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, degs[r], 0, &m));
        CHECK_REL(m.mass[0], 1.0 / 24, 1e-14);
        CHECK_REL(m.mx[0] / m.mass[0], 0.4, 1e-14);
        CHECK_REL(m.my[0] / m.mass[0], 0.4, 1e-14);
        if (degs[r] >= 4) CHECK_REL(m.e2[0], e2, 1e-13);
    }
    cvt_moments_free(&m);
    cvt_density_delete(d);
}

static void test_regular_hexagon(void)
{
    /* int |y - c|^2 over a regular hexagon of area A is 5/(18 sqrt 3) A^2;
     * a tiny one far from the origin checks that nothing cancels. */
    cvt_density *u = density("uniform", CVT_FIELD_DENSITY);
    if (!u) return;
    const double G2 = 5.0 / (18.0 * sqrt(3.0));
    const double R[3] = {1.0, 0.01, 1e-5}, C[3][2] = {{0, 0}, {0.3, 0.7}, {1e3, -2e3}};
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    for (int t = 0; t < 3; t++) {
        double x[6], y[6], rx[6], ry[6];
        for (int k = 0; k < 6; k++) {
            rx[k] = R[t] * cos(PI / 3 * k + 0.1);
            ry[k] = R[t] * sin(PI / 3 * k + 0.1);
            x[k] = C[t][0] + rx[k];
            y[k] = C[t][1] + ry[k];
            rx[k] = x[k] - C[t][0]; /* exact: the rounded shape */
            ry[k] = y[k] - C[t][1];
        }
        fx_reset();
        fx_add(x, y, 6, C[t][0], C[t][1]);
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, u, 5, 1, &m));
        const double A = 1.5 * sqrt(3.0) * R[t] * R[t];
        /* the rounded vertices perturb the shape by ~|C| eps / R */
        const double tol = 1e-13 + 8 * DBL_EPSILON * (1 + fabs(C[t][0]) + fabs(C[t][1])) / R[t];
        CHECK_REL(m.mass[0], A, tol);
        CHECK_REL(m.e2[0], G2 * A * A, 2 * tol);
        CHECK_NEAR(m.mx[0] / m.mass[0], C[t][0], 1e-13 * R[t] + 4 * DBL_EPSILON * fabs(C[t][0]));
        /* against Green's theorem on the same (rounded) vertices, relative
         * to the centre, so the comparison is tight */
        exact_cell g = green(rx, ry, 6, 0, 0);
        CHECK_REL(m.mass[0], g.mass, 1e-12);
        CHECK_REL(m.e2[0], g.e2, 1e-12);
        /* the L-inf energy of the hexagon: sectors by clipping */
        poly one = {"1", 1, 0, {0}, {0}, {1}};
        exact_cell e = exact(rx, ry, 6, &one, 0, 0);
        CHECK_REL(m.einf[0], e.einf, 1e-12);
    }
    cvt_moments_free(&m);
    cvt_density_delete(u);
}

static void test_random_polygons_uniform(void)
{
    cvt_density *u = density("uniform", CVT_FIELD_DENSITY);
    if (!u) return;
    cvt_rng rng;
    cvt_rng_seed(&rng, 7);
    fx_reset();
    double xs[1000][MAXV], ys[1000][MAXV];
    int ns[1000];
    for (int c = 0; c < 1000; c++) {
        const double cx = 0.2 + 0.6 * cvt_rng_uniform(&rng);
        const double cy = 0.2 + 0.6 * cvt_rng_uniform(&rng);
        /* half convex (rmin = 1), half star-shaped */
        ns[c] = random_star(&rng, cx, cy, 0.15, c % 2 ? 0.3 : 1.0, xs[c], ys[c]);
        /* the generator anywhere in the kernel (near the star's centre) */
        const double gx = cx + 0.02 * (cvt_rng_uniform(&rng) - 0.5);
        const double gy = cy + 0.02 * (cvt_rng_uniform(&rng) - 0.5);
        fx_add(xs[c], ys[c], ns[c], gx, gy);
    }
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, u, 2, 1, &m));
    poly one = {"1", 1, 0, {0}, {0}, {1}};
    for (int c = 0; c < 1000; c++) {
        const double gx = F.gen[2 * c], gy = F.gen[2 * c + 1];
        exact_cell g = green(xs[c], ys[c], ns[c], gx, gy);
        CHECK_REL(m.mass[c], g.mass, 1e-13);
        CHECK_REL(m.mx[c], g.mx, 1e-13);
        CHECK_REL(m.my[c], g.my, 1e-13);
        CHECK_REL(m.e2[c], g.e2, 1e-12);
        exact_cell e = exact(xs[c], ys[c], ns[c], &one, gx, gy);
        CHECK_REL(m.einf[c], e.einf, 1e-12);
        /* the same by the test's own quadrature of the constant over the
         * fan, using the public degree-2 rule */
        size_t np;
        const double *b, *w;
        CHECK_OK(cvt_quadrature_rule(2, &np, &b, &w));
        double q2 = 0;
        for (int k = 0; k < ns[c]; k++) {
            const int k1 = (k + 1) % ns[c];
            const double ax = xs[c][k] - gx, ay = ys[c][k] - gy;
            const double bx = xs[c][k1] - gx, by = ys[c][k1] - gy;
            const double A = 0.5 * (ax * by - ay * bx);
            for (size_t p = 0; p < np; p++) {
                const double px = b[3 * p + 1] * ax + b[3 * p + 2] * bx;
                const double py = b[3 * p + 1] * ay + b[3 * p + 2] * by;
                q2 += A * w[p] * (px * px + py * py);
            }
        }
        CHECK_REL(m.e2[c], q2, 1e-13);
    }
    cvt_moments_free(&m);
    cvt_density_delete(u);
}

/* Many cells (so that cells straddle evaluation blocks), empty cells between
 * them, polynomial densities, every rule: exact where the degree allows. */
static void test_polynomial_density_all_rules(void)
{
    static const poly polys[3] = {
        {"2 + x - 0.5*y", 3, 1, {0, 1, 0}, {0, 0, 1}, {2, 1, -0.5}},
        {"1.5 + x*x - 0.75*x*y + 0.5*y*y", 4, 2, {0, 2, 1, 0}, {0, 0, 1, 2},
         {1.5, 1, -0.75, 0.5}},
        {"1 + x*x*x + 2*x*y*y + 0.25*y", 4, 3, {0, 3, 1, 0}, {0, 0, 2, 1},
         {1, 1, 2, 0.25}},
    };
    cvt_rng rng;
    cvt_rng_seed(&rng, 11);
    enum { NC = 600 };
    static double xs[NC][MAXV], ys[NC][MAXV];
    static int ns[NC];
    fx_reset();
    for (int c = 0; c < NC; c++) {
        if (c % 7 == 3) { /* an empty cell */
            ns[c] = 0;
            fx_add(NULL, NULL, 0, 0.5, 0.5);
            continue;
        }
        const double cx = 0.15 + 0.7 * cvt_rng_uniform(&rng);
        const double cy = 0.15 + 0.7 * cvt_rng_uniform(&rng);
        ns[c] = random_star(&rng, cx, cy, 0.1, c % 2 ? 0.25 : 1.0, xs[c], ys[c]);
        fx_add(xs[c], ys[c], ns[c], cx, cy);
    }
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    size_t nd;
    const int *deg = cvt_quadrature_degrees(&nd);
    for (int p = 0; p < 3; p++) {
        cvt_density *d = density(polys[p].text, CVT_FIELD_DENSITY);
        if (!d) continue;
        exact_cell ex[NC];
        for (int c = 0; c < NC; c++)
            if (ns[c])
                ex[c] = exact(xs[c], ys[c], ns[c], &polys[p], F.gen[2 * c],
                              F.gen[2 * c + 1]);
        for (size_t r = 0; r < nd; r++) {
            const int dg = deg[r], dr = polys[p].deg;
            if (dg < dr) continue;
            for (int linf = 0; linf < 2; linf++) {
                CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, dg, linf, &m));
                CHECK(m.n == NC);
                int bad = 0;
                for (int c = 0; c < NC && bad < 3; c++) {
                    if (!ns[c]) {
                        bad += m.mass[c] != 0 || m.mx[c] != 0 || m.my[c] != 0 ||
                               m.e2[c] != 0 || (linf && m.einf[c] != 0);
                        continue;
                    }
                    const double tol = 1e-13;
                    const int b0 = fabs(m.mass[c] - ex[c].mass) > tol * ex[c].mass;
                    const int b1 = dg >= dr + 1 &&
                                   (fabs(m.mx[c] - ex[c].mx) > tol * fabs(ex[c].mx) ||
                                    fabs(m.my[c] - ex[c].my) > tol * fabs(ex[c].my));
                    const int b2 = dg >= dr + 2 &&
                                   fabs(m.e2[c] - ex[c].e2) > 4 * tol * ex[c].e2;
                    const int b3 = linf && dg >= dr + 2 &&
                                   fabs(m.einf[c] - ex[c].einf) > 4 * tol * ex[c].einf;
                    CHECK_MSG(!(b0 | b1 | b2 | b3),
                              "rho %d degree %d linf %d cell %d: mass %.17g/%.17g "
                              "mx %.17g/%.17g e2 %.17g/%.17g einf %.17g/%.17g",
                              p, dg, linf, c, m.mass[c], ex[c].mass, m.mx[c],
                              ex[c].mx, m.e2[c], ex[c].e2, linf ? m.einf[c] : 0,
                              ex[c].einf);
                    bad += b0 | b1 | b2 | b3;
                }
            }
        }
        cvt_density_delete(d);
    }
    cvt_moments_free(&m);
}

/* A generator on the cell's boundary (boundary generators of a conforming
 * CVT) or even outside it: fan triangles of zero or negative area still add
 * up to the cell (winding number one), for every quantity. */
static void test_generator_on_or_outside_cell(void)
{
    static const poly lin = {"2 + x - 0.5*y", 3, 1, {0, 1, 0}, {0, 0, 1}, {2, 1, -0.5}};
    static const poly one = {"1", 1, 0, {0}, {0}, {1}};
    const double x[5] = {0, 0.5, 1, 1, 0}, y[5] = {0, 0, 0, 1, 1};
    const double g[4][2] = {{0.5, 0}, {0, 0}, {1.5, 0.4}, {-0.3, 1.2}};
    cvt_density *d = density(lin.text, CVT_FIELD_DENSITY);
    cvt_density *u = density("uniform", CVT_FIELD_DENSITY);
    if (!d || !u) return;
    fx_reset();
    for (int t = 0; t < 4; t++) fx_add(x, y, 5, g[t][0], g[t][1]);
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    for (int pass = 0; pass < 2; pass++) {
        const poly *p = pass ? &one : &lin;
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, pass ? u : d, 5, 1, &m));
        for (int t = 0; t < 4; t++) {
            exact_cell e = exact(x, y, 5, p, g[t][0], g[t][1]);
            CHECK_REL(m.mass[t], e.mass, 1e-14);
            CHECK_REL(m.mx[t], e.mx, 1e-14);
            CHECK_REL(m.my[t], e.my, 1e-14);
            CHECK_REL(m.e2[t], e.e2, 1e-13);
            CHECK_REL(m.einf[t], e.einf, 1e-13);
        }
    }
    cvt_moments_free(&m);
    cvt_density_delete(d);
    cvt_density_delete(u);
}

/* Fan triangles of zero area (the generator on a vertex, a repeated
 * vertex) are left out wherever they fall in the cell (first, among the
 * first four, last, the closing edge), with and without the L-inf energy;
 * the sums stay exact. */
static void test_zero_area_triangles(void)
{
    static const poly lin = {"2 + x - 0.5*y", 3, 1, {0, 1, 0}, {0, 0, 1}, {2, 1, -0.5}};
    cvt_density *d = density(lin.text, CVT_FIELD_DENSITY);
    if (!d) return;
    enum { NV = 9 };
    double x[NV + 1], y[NV + 1];
    for (int k = 0; k < NV; k++) {
        x[k] = 0.5 + 0.3 * cos(2 * PI * k / NV + 0.1);
        y[k] = 0.4 + 0.25 * sin(2 * PI * k / NV + 0.1);
    }
    /* the same polygon with vertex 5 repeated */
    double xr[NV + 1], yr[NV + 1];
    for (int k = 0, j = 0; k < NV; k++) {
        xr[j] = x[k], yr[j++] = y[k];
        if (k == 5) xr[j] = x[k], yr[j++] = y[k];
    }
    const int at[5] = {0, 2, 3, 5, NV - 1};
    fx_reset();
    for (int c = 0; c < 5; c++) fx_add(x, y, NV, x[at[c]], y[at[c]]);
    fx_add(xr, yr, NV + 1, 0.5, 0.41);
    fx_add(xr, yr, NV + 1, xr[6], yr[6]);
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    for (int linf = 0; linf <= 1; linf++) {
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, 5, linf, &m));
        for (int c = 0; c < 7; c++) {
            exact_cell e = exact(x, y, NV, &lin, F.gen[2 * c], F.gen[2 * c + 1]);
            CHECK_REL(m.mass[c], e.mass, 1e-14);
            CHECK_REL(m.mx[c], e.mx, 1e-14);
            CHECK_REL(m.my[c], e.my, 1e-14);
            CHECK_REL(m.e2[c], e.e2, 1e-13);
            if (linf) CHECK_REL(m.einf[c], e.einf, 1e-13);
        }
    }
    cvt_moments_free(&m);
    cvt_density_delete(d);
}

/* A cell with no vertices, or whose fan triangles all have zero area (a
 * flat polygon), gets zeros whatever the output arrays held, between and
 * after ordinary cells; the ordinary cells are unaffected. */
static void test_empty_cells_zero(void)
{
    cvt_density *d = density("1 + x*y", CVT_FIELD_DENSITY);
    if (!d) return;
    const double sx[4] = {0, 1, 1, 0}, sy[4] = {0, 0, 1, 1};
    const double fx[3] = {0, 0.5, 1}, fy[3] = {0, 0.5, 1}; /* flat */
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    for (int linf = 0; linf <= 1; linf++) {
        fx_reset();
        fx_add(sx, sy, 4, 0.5, 0.5);
        fx_add(sx, sy, 0, 0.5, 0.5);
        fx_add(fx, fy, 3, 0.25, 0.25);
        fx_add(sx, sy, 4, 0.4, 0.6);
        fx_add(fx, fy, 3, 0.5, 0.5);
        fx_add(sx, sy, 0, 0.5, 0.5);
        CHECK_OK(cvt_moments_reserve(&m, 6));
        for (int c = 0; c < 6; c++)
            m.mass[c] = m.mx[c] = m.my[c] = m.e2[c] = m.einf[c] = -1;
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, 5, linf, &m));
        for (int c = 0; c < 6; c++) {
            if (c == 0 || c == 3) {
                CHECK_REL(m.mass[c], 1.25, 1e-14);
                continue;
            }
            CHECK(m.mass[c] == 0 && m.mx[c] == 0 && m.my[c] == 0 && m.e2[c] == 0);
            CHECK(linf ? m.einf[c] == 0 : m.einf[c] == -1);
        }
    }
    cvt_moments_free(&m);
    cvt_density_delete(d);
}

/* mass, moments and e2 do not depend on want_linf; without it einf is left
 * alone. */
static void test_linf_flag(void)
{
    cvt_density *d = density("1 + x*y", CVT_FIELD_DENSITY);
    if (!d) return;
    cvt_rng rng;
    cvt_rng_seed(&rng, 5);
    fx_reset();
    for (int c = 0; c < 200; c++) {
        double x[MAXV], y[MAXV];
        const double cx = cvt_rng_uniform(&rng), cy = cvt_rng_uniform(&rng);
        int n = random_star(&rng, cx, cy, 0.05, 0.5, x, y);
        fx_add(x, y, n, cx, cy);
    }
    cvt_moments a, b;
    cvt_moments_init(&a, NULL);
    cvt_moments_init(&b, NULL);
    CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, 7, 1, &a));
    CHECK_OK(cvt_moments_reserve(&b, 200));
    for (int c = 0; c < 200; c++) b.einf[c] = -1;
    CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, 7, 0, &b));
    for (int c = 0; c < 200; c++) {
        CHECK(a.mass[c] == b.mass[c] && a.mx[c] == b.mx[c] &&
              a.my[c] == b.my[c] && a.e2[c] == b.e2[c]);
        CHECK(b.einf[c] == -1);
        /* |d|_inf <= |d|_2 <= sqrt 2 |d|_inf */
        CHECK(a.einf[c] <= a.e2[c] && a.e2[c] <= 2 * a.einf[c]);
    }
    cvt_moments_free(&a);
    cvt_moments_free(&b);
    cvt_density_delete(d);
}

/* A cell's results do not depend on its neighbours: the cells integrated
 * all at once (where a cell's triangles may straddle the internal blocks of
 * evaluation points, and cells of up to 60 vertices take several blocks of
 * the larger rules) equal, bit for bit, each cell integrated alone, for
 * every rule and both settings of want_linf.  Repeated calls give the same
 * bits. */
static void test_cells_independent(void)
{
    cvt_density *d = density("1 + x*y + 0.5*sin(3*x)", CVT_FIELD_DENSITY);
    if (!d) return;
    enum { NC = 150 };
    static double cx_[NC][MAXV], cy_[NC][MAXV], g_[NC][2];
    static int nv_[NC];
    cvt_rng rng;
    cvt_rng_seed(&rng, 11);
    for (int c = 0; c < NC; c++) {
        g_[c][0] = cvt_rng_uniform(&rng);
        g_[c][1] = cvt_rng_uniform(&rng);
        if (c % 17 == 3) {
            /* a many-sided star */
            const int n = 40 + (int)(cvt_rng_uniform(&rng) * 21);
            for (int k = 0; k < n; k++) {
                const double th = 2 * PI * (k + 0.5 * cvt_rng_uniform(&rng)) / n;
                const double rad = 0.03 * (0.6 + 0.4 * cvt_rng_uniform(&rng));
                cx_[c][k] = g_[c][0] + rad * cos(th);
                cy_[c][k] = g_[c][1] + rad * sin(th);
            }
            nv_[c] = n;
        } else {
            nv_[c] = random_star(&rng, g_[c][0], g_[c][1], 0.03, 0.5, cx_[c],
                                 cy_[c]);
        }
    }
    size_t nd;
    const int *deg = cvt_quadrature_degrees(&nd);
    cvt_moments all, one, again;
    cvt_moments_init(&all, NULL);
    cvt_moments_init(&one, NULL);
    cvt_moments_init(&again, NULL);
    for (size_t r = 0; r < nd; r++)
        for (int linf = 0; linf <= 1; linf++) {
            fx_reset();
            for (int c = 0; c < NC; c++)
                fx_add(cx_[c], cy_[c], nv_[c], g_[c][0], g_[c][1]);
            CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, deg[r], linf, &all));
            CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, deg[r], linf, &again));
            int same = 1;
            for (int c = 0; c < NC; c++) {
                same &= all.mass[c] == again.mass[c] && all.mx[c] == again.mx[c] &&
                        all.my[c] == again.my[c] && all.e2[c] == again.e2[c] &&
                        (!linf || all.einf[c] == again.einf[c]);
            }
            CHECK_MSG(same, "degree %d, linf %d: repeated call differs", deg[r], linf);
            int alone = 1;
            for (int c = 0; c < NC; c++) {
                fx_reset();
                fx_add(cx_[c], cy_[c], nv_[c], g_[c][0], g_[c][1]);
                CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, deg[r], linf, &one));
                alone &= all.mass[c] == one.mass[0] && all.mx[c] == one.mx[0] &&
                         all.my[c] == one.my[0] && all.e2[c] == one.e2[0] &&
                         (!linf || all.einf[c] == one.einf[0]);
                CHECK(all.mass[c] > 0);
            }
            CHECK_MSG(alone, "degree %d, linf %d: a cell alone differs", deg[r], linf);
        }
    cvt_moments_free(&all);
    cvt_moments_free(&one);
    cvt_moments_free(&again);
    cvt_density_delete(d);
}

/* A negative or NaN density value at a single cell among many is found
 * wherever that cell falls among the blocks of evaluation points: first,
 * in the middle or last. */
static void test_bad_value_anywhere(void)
{
    /* negative, resp. NaN, only for x > 0.95 */
    cvt_density *neg = density("fmin(1, 20*(0.95 - x))", CVT_FIELD_DENSITY);
    cvt_density *nan_ = density("sqrt(0.95 - x)", CVT_FIELD_DENSITY);
    if (!neg || !nan_) return;
    enum { NC = 97 };
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    for (int bad = 0; bad < NC; bad += 8) {
        cvt_rng rng;
        cvt_rng_seed(&rng, 3);
        fx_reset();
        for (int c = 0; c < NC; c++) {
            double x[MAXV], y[MAXV];
            const double cx = c == bad ? 0.98 : 0.9 * cvt_rng_uniform(&rng);
            const double cy = cvt_rng_uniform(&rng);
            const int n = random_star(&rng, cx, cy, 0.01, 0.5, x, y);
            fx_add(x, y, n, cx, cy);
        }
        for (int linf = 0; linf <= 1; linf++) {
            CHECK_MSG(cvt_integrate_serial(&F.cells, F.gen, neg, 5, linf, &m) ==
                          CVT_ERR_INPUT, "negative value in cell %d missed", bad);
            CHECK_MSG(cvt_integrate_serial(&F.cells, F.gen, nan_, 7, linf, &m) ==
                          CVT_ERR_INPUT, "NaN in cell %d missed", bad);
        }
        /* without the bad cell, both are fine */
        F.cells.n = (size_t)bad;
        if (bad > 0) {
            CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, neg, 5, 1, &m));
            CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, nan_, 7, 0, &m));
        }
    }
    cvt_moments_free(&m);
    cvt_density_delete(neg);
    cvt_density_delete(nan_);
}

/* A density value of -0 is zero, not negative; the smallest negative value
 * is an error.  Half of each cell has the special value, the other half 1. */
static void test_negative_zero_density(void)
{
    cvt_density *nz = density("x < 0.5 ? -0.0 : 1", CVT_FIELD_DENSITY);
    cvt_density *tiny = density("x < 0.5 ? -4.9e-324 : 1", CVT_FIELD_DENSITY);
    if (!nz || !tiny) return;
    const double x[4] = {0.3, 0.7, 0.7, 0.3}, y[4] = {0.2, 0.2, 0.6, 0.6};
    fx_reset();
    for (int c = 0; c < 9; c++) fx_add(x, y, 4, 0.5 + 0.01 * (c - 4), 0.4);
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    for (int linf = 0; linf <= 1; linf++) {
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, nz, 5, linf, &m));
        for (int c = 0; c < 9; c++) CHECK(m.mass[c] > 0 && m.mass[c] < 0.16);
        CHECK(cvt_integrate_serial(&F.cells, F.gen, tiny, 5, linf, &m) ==
              CVT_ERR_INPUT);
    }
    cvt_moments_free(&m);
    cvt_density_delete(nz);
    cvt_density_delete(tiny);
}

/* rho = 1 / (0.05 + x^2 + y^2): the rules against a brute-force composite
 * quadrature (the highest rule on 4^4 sub-triangles of each fan triangle);
 * the error falls with the degree. */
static void composite(const double *a, const double *b, const double *c,
                      int level, double gx, double gy, double *acc)
{
    if (level > 0) {
        const double ab[2] = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2};
        const double bc[2] = {(b[0] + c[0]) / 2, (b[1] + c[1]) / 2};
        const double ca[2] = {(c[0] + a[0]) / 2, (c[1] + a[1]) / 2};
        composite(a, ab, ca, level - 1, gx, gy, acc);
        composite(ab, b, bc, level - 1, gx, gy, acc);
        composite(ca, bc, c, level - 1, gx, gy, acc);
        composite(bc, ca, ab, level - 1, gx, gy, acc);
        return;
    }
    size_t np;
    const double *bb, *w;
    size_t nd;
    const int *deg = cvt_quadrature_degrees(&nd);
    cvt_quadrature_rule(deg[nd - 1], &np, &bb, &w);
    const double A = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
    for (size_t k = 0; k < np; k++) {
        const double x = bb[3 * k] * a[0] + bb[3 * k + 1] * b[0] + bb[3 * k + 2] * c[0];
        const double y = bb[3 * k] * a[1] + bb[3 * k + 1] * b[1] + bb[3 * k + 2] * c[1];
        const double r = 1.0 / (0.05 + x * x + y * y);
        const double wr = A * w[k] * r;
        acc[0] += wr;
        acc[1] += wr * x;
        acc[2] += wr * y;
        acc[3] += wr * ((x - gx) * (x - gx) + (y - gy) * (y - gy));
    }
}

static void test_smooth_density_convergence(void)
{
    cvt_density *d = density("1/(0.05 + x*x + y*y)", CVT_FIELD_DENSITY);
    if (!d) return;
    const double x[5] = {0.3, 0.5, 0.55, 0.4, 0.25}, y[5] = {0.0, 0.05, 0.25, 0.3, 0.15};
    const double gx = 0.4, gy = 0.15;
    double ref[4] = {0, 0, 0, 0};
    for (int k = 0; k < 5; k++) {
        const double g[2] = {gx, gy}, a[2] = {x[k], y[k]};
        const double b[2] = {x[(k + 1) % 5], y[(k + 1) % 5]};
        composite(g, a, b, 4, gx, gy, ref);
    }
    fx_reset();
    fx_add(x, y, 5, gx, gy);
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    size_t nd;
    const int *deg = cvt_quadrature_degrees(&nd);
    double err_first = 0, err_last = 0;
    for (size_t r = 0; r < nd; r++) {
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, d, deg[r], 0, &m));
        const double cxe = fabs(m.mx[0] / m.mass[0] - ref[1] / ref[0]) +
                           fabs(m.my[0] / m.mass[0] - ref[2] / ref[0]);
        const double err = fabs(m.mass[0] - ref[0]) / ref[0] + cxe;
        if (getenv("VERBOSE")) fprintf(stderr, "  degree %d: error %.3g\n", deg[r], err);
        if (r == 0) err_first = err;
        err_last = err;
    }
    CHECK_MSG(err_last < 1e-11, "degree %d error %.3g", deg[nd - 1], err_last);
    CHECK(err_first > 1e6 * err_last);
    CHECK_REL(m.e2[0], ref[3], 1e-9);
    cvt_moments_free(&m);
    cvt_density_delete(d);
}

static void test_errors(void)
{
    const double x[4] = {0, 1, 1, 0}, y[4] = {0, 0, 1, 1};
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    fx_reset();
    fx_add(x, y, 4, 0.5, 0.5);
    cvt_density *u = density("uniform", CVT_FIELD_DENSITY);
    cvt_density *neg = density("x - 0.5", CVT_FIELD_DENSITY);
    cvt_density *inf = density("1/(x - x)", CVT_FIELD_DENSITY);
    cvt_density *cneg = density("-2", CVT_FIELD_DENSITY);
    if (u) {
        CHECK(cvt_integrate_serial(&F.cells, F.gen, u, 0, 0, &m) == CVT_ERR_INPUT);
        CHECK(cvt_integrate_serial(&F.cells, F.gen, u, 99, 0, &m) == CVT_ERR_INPUT);
        /* any degree is exact for a uniform density */
        CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, u, 1, 1, &m));
        CHECK_REL(m.e2[0], 1.0 / 6, 1e-14);
        CHECK_REL(m.einf[0], 1.0 / 8, 1e-14);
    }
    if (neg) CHECK(cvt_integrate_serial(&F.cells, F.gen, neg, 5, 0, &m) == CVT_ERR_INPUT);
    if (inf) CHECK(cvt_integrate_serial(&F.cells, F.gen, inf, 5, 1, &m) == CVT_ERR_INPUT);
    if (cneg) CHECK(cvt_integrate_serial(&F.cells, F.gen, cneg, 5, 0, &m) == CVT_ERR_INPUT);
    /* a NaN vertex */
    const double xn[4] = {0, NAN, 1, 0};
    fx_reset();
    fx_add(xn, y, 4, 0.5, 0.5);
    if (u) CHECK(cvt_integrate_serial(&F.cells, F.gen, u, 5, 0, &m) == CVT_ERR_INPUT);
    if (neg) CHECK(cvt_integrate_serial(&F.cells, F.gen, neg, 5, 0, &m) == CVT_ERR_INPUT);
    /* no cells at all */
    fx_reset();
    if (u) CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, u, 5, 0, &m));
    CHECK(m.n == 0);
    cvt_moments_free(&m);
    cvt_density_delete(u);
    cvt_density_delete(neg);
    cvt_density_delete(inf);
    cvt_density_delete(cneg);
}

/* An allocator that fails its k-th call. */
typedef struct failing { int calls, fail_at; } failing;
static void *f_alloc(void *ctx, size_t n)
{
    failing *f = ctx;
    return ++f->calls == f->fail_at ? NULL : malloc(n);
}
static void *f_realloc(void *ctx, void *p, size_t o, size_t n)
{
    failing *f = ctx;
    (void)o;
    return ++f->calls == f->fail_at ? NULL : realloc(p, n);
}
static void f_free(void *ctx, void *p)
{
    (void)ctx;
    free(p);
}

static void test_alloc_failure(void)
{
    const double x[4] = {0, 1, 1, 0}, y[4] = {0, 0, 1, 1};
    cvt_density *u = density("uniform", CVT_FIELD_DENSITY);
    if (!u) return;
    fx_reset();
    for (int c = 0; c < 100; c++) fx_add(x, y, 4, 0.5, 0.5);
    for (int k = 1; k <= 6; k++) {
        failing f = {0, k};
        cvt_allocator a = {f_alloc, f_realloc, f_free, &f};
        cvt_moments m;
        cvt_moments_init(&m, &a);
        cvt_status s = cvt_integrate_serial(&F.cells, F.gen, u, 5, 1, &m);
        CHECK(k <= 5 ? s == CVT_ERR_NOMEM : s == CVT_OK);
        if (s == CVT_ERR_NOMEM) {
            /* a later try with memory available succeeds */
            f.fail_at = 0;
            CHECK_OK(cvt_integrate_serial(&F.cells, F.gen, u, 5, 1, &m));
        }
        CHECK(m.n == 100 && m.cap >= 100);
        CHECK_REL(m.mass[99], 1.0, 1e-15);
        /* growing within the capacity allocates nothing */
        const int before = f.calls;
        CHECK_OK(cvt_moments_reserve(&m, 50));
        CHECK(f.calls == before);
        cvt_moments_free(&m);
    }
    cvt_density_delete(u);
}

int main(void)
{
    RUN(test_rules_monomials);
    RUN(test_square_uniform);
    RUN(test_square_linear_density);
    RUN(test_triangle_xy_density);
    RUN(test_regular_hexagon);
    RUN(test_random_polygons_uniform);
    RUN(test_polynomial_density_all_rules);
    RUN(test_generator_on_or_outside_cell);
    RUN(test_zero_area_triangles);
    RUN(test_empty_cells_zero);
    RUN(test_linf_flag);
    RUN(test_cells_independent);
    RUN(test_bad_value_anywhere);
    RUN(test_negative_zero_density);
    RUN(test_smooth_density_convergence);
    RUN(test_errors);
    RUN(test_alloc_failure);
    return harness_summary("test_integrate");
}
