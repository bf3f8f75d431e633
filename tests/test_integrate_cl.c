/* test_integrate_cl: the OpenCL centroid backend against the serial path
 * (cvt_integrate_serial) and against closed forms.
 *
 * Cells are random convex polygons (points on random ellipses, 3..12
 * vertices, some cells empty) around random generators.  Checks:
 * - per cell, every degree, three densities: mass, centroid, e2 and einf
 *   agree with the serial path to 1e-12 relative;
 * - uniform density: mass, centroid and e2 agree with the polygon's closed
 *   forms (shoelace sums) to 1e-12;
 * - 1 and 2 compute units give byte-identical results;
 * - one context reused over different cell sets and degrees;
 * - a density that is negative somewhere gives CVT_ERR_INPUT;
 * - a density source that does not compile gives CVT_ERR_CL with the build
 *   log and the source in the message;
 * - no OpenCL platform (a child process run with OCL_ICD_VENDORS naming an
 *   empty directory) gives CVT_ERR_CL and a one-line cause;
 * - the kernel's order of cells changes no bit of a result;
 * - POCL_MAX_PTHREAD_COUNT above the number of CPUs (a child process) still
 *   works: PoCL's workers are then not pinned.
 * Tests that need a device are skipped, saying why, when none exists.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cvt_integrate.h"
#include "cvt_integrate_cl.h"
#include "harness.h"

static char no_device[1100]; /* why there is no usable device, "" if there is */

typedef struct cellset {
    cvt_cells c;
    double *gen;
} cellset;

static void cellset_make(cellset *s, uint64_t seed, size_t n, int kmin,
                         int kmax)
{
    cvt_rng r;
    cvt_rng_seed(&r, seed);
    memset(s, 0, sizeof *s);
    s->c.n = n;
    s->c.start = malloc((n + 1) * sizeof(cvt_idx));
    s->c.vx = malloc(n * (size_t)kmax * sizeof(double));
    s->c.vy = malloc(n * (size_t)kmax * sizeof(double));
    s->c.cap_n = n + 1;
    s->c.cap_v = n * (size_t)kmax;
    s->gen = malloc(2 * n * sizeof(double));
    size_t nv = 0;
    for (size_t i = 0; i < n; i++) {
        s->c.start[i] = (cvt_idx)nv;
        double gx = cvt_rng_uniform(&r), gy = cvt_rng_uniform(&r);
        s->gen[2 * i] = gx;
        s->gen[2 * i + 1] = gy;
        if (i % 97 == 13) continue; /* an empty cell, like a duplicate's */
        int k = kmin + (int)(cvt_rng_uniform(&r) * (kmax - kmin + 1));
        if (k > kmax) k = kmax;
        /* Points on an ellipse about g, at sorted random angles with every
         * gap below pi: convex, counter-clockwise, g inside. */
        double ra = 1e-3 + 0.05 * cvt_rng_uniform(&r);
        double rb = ra * (0.3 + 0.7 * cvt_rng_uniform(&r));
        double rot = 6.283185307179586 * cvt_rng_uniform(&r);
        double ang[16], acc = 0;
        for (int j = 0; j < k; j++) {
            ang[j] = acc;
            acc += 0.3 + cvt_rng_uniform(&r);
        }
        double sc = 6.283185307179586 / acc;
        for (int j = 0; j < k; j++) {
            double t = ang[j] * sc, ex = ra * cos(t), ey = rb * sin(t);
            s->c.vx[nv] = gx + ex * cos(rot) - ey * sin(rot);
            s->c.vy[nv] = gy + ex * sin(rot) + ey * cos(rot);
            nv++;
        }
    }
    s->c.start[n] = (cvt_idx)nv;
}

static void cellset_free(cellset *s)
{
    free(s->c.start);
    free(s->c.vx);
    free(s->c.vy);
    free(s->gen);
}

static cvt_density *density(const char *text)
{
    cvt_density *d = NULL;
    cvt_density_error err;
    if (cvt_density_new(text, CVT_FIELD_DENSITY, NULL, &d, &err) != CVT_OK)
        return NULL;
    return d;
}

static cvt_cl_ctx *context(const cvt_density *rho, int units, int degree)
{
    cvt_cl_options o = cvt_cl_options_default();
    o.rho = rho;
    o.n_units = units;
    o.degree = degree;
    cvt_cl_ctx *c = NULL;
    char why[4096];
    cvt_status s = cvt_cl_new(&o, &c, why, sizeof why);
    CHECK_MSG(s == CVT_OK, "cvt_cl_new: %s: %s", cvt_status_str(s), why);
    return c;
}

/* Compares every cell; centroids as mx/mass and my/mass. */
static void compare(const cvt_moments *a, const cvt_moments *b, size_t n,
                    int linf, double rel, const char *what)
{
    int bad = 0;
    for (size_t i = 0; i < n && bad < 3; i++) {
        double ma = a->mass[i], mb = b->mass[i];
        int ok = fabs(ma - mb) <= rel * fmax(fabs(ma), fabs(mb));
        if (ma != 0 || mb != 0) {
            double cxa = a->mx[i] / ma, cxb = b->mx[i] / mb;
            double cya = a->my[i] / ma, cyb = b->my[i] / mb;
            ok = ok && fabs(cxa - cxb) <= rel * fmax(fabs(cxa), fabs(cxb));
            ok = ok && fabs(cya - cyb) <= rel * fmax(fabs(cya), fabs(cyb));
        }
        ok = ok && fabs(a->e2[i] - b->e2[i]) <=
                       rel * fmax(fabs(a->e2[i]), fabs(b->e2[i]));
        if (linf)
            ok = ok && fabs(a->einf[i] - b->einf[i]) <=
                           rel * fmax(fabs(a->einf[i]), fabs(b->einf[i]));
        CHECK_MSG(ok, "%s: cell %zu: mass %.17g vs %.17g, mx %.17g vs %.17g, "
                  "e2 %.17g vs %.17g, einf %.17g vs %.17g", what, i, ma, mb,
                  a->mx[i], b->mx[i], a->e2[i], b->e2[i],
                  linf ? a->einf[i] : 0.0, linf ? b->einf[i] : 0.0);
        bad += !ok;
    }
}

static void test_against_serial(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    const char *dens[3] = {"uniform", "cross", "exp(-x)*(2+cos(3*y))"};
    size_t nd = 0;
    const int *deg = cvt_quadrature_degrees(&nd);
    cellset s;
    cellset_make(&s, 11, 3001, 3, 12);
    cvt_moments ser, cl;
    cvt_moments_init(&ser, NULL);
    cvt_moments_init(&cl, NULL);
    for (int d = 0; d < 3; d++) {
        cvt_density *rho = density(dens[d]);
        CHECK_MSG(rho != NULL, "density %s", dens[d]);
        if (!rho) continue;
        cvt_cl_ctx *ctx = context(rho, 0, deg[0]);
        /* the density module prints vector-clean OpenCL C */
        if (ctx) CHECK_MSG(cvt_cl_density_vectorised(ctx), "%s", dens[d]);
        for (size_t k = 0; ctx && k < nd; k++) {
            for (int linf = 0; linf <= 1; linf++) {
                CHECK_OK(cvt_integrate_serial(&s.c, s.gen, rho, deg[k], linf,
                                              &ser));
                cvt_status st = cvt_cl_integrate(ctx, &s.c, s.gen, deg[k], linf,
                                                 &cl);
                CHECK_MSG(st == CVT_OK, "%s", cvt_cl_error(ctx));
                CHECK(cl.n == s.c.n);
                char what[96];
                snprintf(what, sizeof what, "%s degree %d linf %d", dens[d],
                         deg[k], linf);
                if (st == CVT_OK) compare(&ser, &cl, s.c.n, linf, 1e-12, what);
            }
        }
        cvt_cl_delete(ctx);
        cvt_density_delete(rho);
    }
    cvt_moments_free(&ser);
    cvt_moments_free(&cl);
    cellset_free(&s);
}

/* Uniform density: the rule is exact, so the moments are the polygon's. */
static void test_uniform_closed_form(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    cellset s;
    cellset_make(&s, 5, 1000, 3, 12);
    cvt_density *rho = density("uniform");
    CHECK(rho != NULL);
    if (!rho) return;
    size_t nd = 0;
    const int *deg = cvt_quadrature_degrees(&nd);
    int d2 = deg[nd - 1]; /* e2 needs degree 2; the highest has it */
    cvt_cl_ctx *ctx = context(rho, 0, d2);
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    if (ctx) CHECK_OK(cvt_cl_integrate(ctx, &s.c, s.gen, d2, 0, &m));
    for (size_t i = 0; ctx && i < s.c.n; i++) {
        double gx = s.gen[2 * i], gy = s.gen[2 * i + 1];
        double a = 0, sx = 0, sy = 0, e2 = 0;
        for (cvt_idx k = s.c.start[i]; k < s.c.start[i + 1]; k++) {
            cvt_idx kn = k + 1 < s.c.start[i + 1] ? k + 1 : s.c.start[i];
            double px = s.c.vx[k] - gx, py = s.c.vy[k] - gy;
            double qx = s.c.vx[kn] - gx, qy = s.c.vy[kn] - gy;
            double t = 0.5 * (px * qy - py * qx);
            a += t;
            sx += t * (px + qx) / 3;
            sy += t * (py + qy) / 3;
            e2 += t / 6 * (px * px + py * py + qx * qx + qy * qy + px * qx +
                           py * qy);
        }
        double tol = 1e-12 * fmax(a, 1e-300);
        CHECK_NEAR(m.mass[i], a, tol);
        CHECK_NEAR(m.mx[i], gx * a + sx, 1e-12 * fabs(gx * a + sx) + tol);
        CHECK_NEAR(m.my[i], gy * a + sy, 1e-12 * fabs(gy * a + sy) + tol);
        CHECK_NEAR(m.e2[i], e2, 1e-12 * e2 + 1e-300);
    }
    cvt_moments_free(&m);
    cvt_cl_delete(ctx);
    cvt_density_delete(rho);
    cellset_free(&s);
}

static void test_units_identical(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    cvt_density *rho = density("cross");
    CHECK(rho != NULL);
    if (!rho) return;
    cvt_cl_ctx *c1 = context(rho, 1, 5);
    if (c1 && cvt_cl_units(c1) != 1) CHECK(cvt_cl_units(c1) == 1);
    cvt_cl_ctx *c2 = NULL;
    {
        cvt_cl_options o = cvt_cl_options_default();
        o.rho = rho;
        o.n_units = 2;
        char why[1024];
        if (cvt_cl_new(&o, &c2, why, sizeof why) != CVT_OK) {
            cvt_cl_delete(c1);
            cvt_density_delete(rho);
            SKIP("no device with 2 compute units: %s", why);
        }
    }
    cellset s;
    cellset_make(&s, 23, 20000, 3, 12);
    cvt_moments m1, m2;
    cvt_moments_init(&m1, NULL);
    cvt_moments_init(&m2, NULL);
    if (c1) CHECK_OK(cvt_cl_integrate(c1, &s.c, s.gen, 5, 1, &m1));
    CHECK_OK(cvt_cl_integrate(c2, &s.c, s.gen, 5, 1, &m2));
    size_t b = s.c.n * sizeof(double);
    if (c1) {
        CHECK(memcmp(m1.mass, m2.mass, b) == 0);
        CHECK(memcmp(m1.mx, m2.mx, b) == 0);
        CHECK(memcmp(m1.my, m2.my, b) == 0);
        CHECK(memcmp(m1.e2, m2.e2, b) == 0);
        CHECK(memcmp(m1.einf, m2.einf, b) == 0);
    }
    cvt_moments_free(&m1);
    cvt_moments_free(&m2);
    cvt_cl_delete(c1);
    cvt_cl_delete(c2);
    cvt_density_delete(rho);
    cellset_free(&s);
}

/* The kernel orders each work-item's cells by vertex count; padding lanes
 * add exact zeros, so the order changes no bit of any result: the same
 * cells with and without the order (cellset_make mixes 3 to 12 vertices,
 * so the two block layouts differ). */
static void test_order_identical(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    cvt_density *rho = density("cross");
    CHECK(rho != NULL);
    if (!rho) return;
    cvt_cl_ctx *c[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        cvt_cl_options o = cvt_cl_options_default();
        o.rho = rho;
        o.order_by_count = k;
        char why[1024];
        CHECK_OK(cvt_cl_new(&o, &c[k], why, sizeof why));
    }
    cellset s;
    cellset_make(&s, 29, 5000, 3, 12);
    cvt_moments m[2];
    for (int k = 0; k < 2; k++) {
        cvt_moments_init(&m[k], NULL);
        if (c[k]) CHECK_OK(cvt_cl_integrate(c[k], &s.c, s.gen, 5, 1, &m[k]));
    }
    size_t b = s.c.n * sizeof(double);
    if (c[0] && c[1]) {
        CHECK(memcmp(m[0].mass, m[1].mass, b) == 0);
        CHECK(memcmp(m[0].mx, m[1].mx, b) == 0);
        CHECK(memcmp(m[0].my, m[1].my, b) == 0);
        CHECK(memcmp(m[0].e2, m[1].e2, b) == 0);
        CHECK(memcmp(m[0].einf, m[1].einf, b) == 0);
    }
    for (int k = 0; k < 2; k++) {
        cvt_moments_free(&m[k]);
        cvt_cl_delete(c[k]);
    }
    cvt_density_delete(rho);
    cellset_free(&s);
}

/* One context, cell sets of different sizes and shapes, degrees changing. */
static void test_reuse(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    cvt_density *rho = density("1 + x*x + 2*y*y*y");
    CHECK(rho != NULL);
    if (!rho) return;
    size_t nd = 0;
    const int *deg = cvt_quadrature_degrees(&nd);
    cvt_cl_ctx *ctx = context(rho, 0, deg[0]);
    cvt_moments ser, cl;
    cvt_moments_init(&ser, NULL);
    cvt_moments_init(&cl, NULL);
    const size_t sizes[4] = {1, 7, 5000, 9};
    for (int t = 0; ctx && t < 4; t++) {
        cellset s;
        cellset_make(&s, 100 + (uint64_t)t, sizes[t], 3 + t, 6 + 2 * t);
        int d = deg[(size_t)t % nd];
        CHECK_OK(cvt_integrate_serial(&s.c, s.gen, rho, d, 1, &ser));
        CHECK_OK(cvt_cl_integrate(ctx, &s.c, s.gen, d, 1, &cl));
        compare(&ser, &cl, s.c.n, 1, 1e-12, "reuse");
        cellset_free(&s);
    }
    cvt_moments_free(&ser);
    cvt_moments_free(&cl);
    cvt_cl_delete(ctx);
    cvt_density_delete(rho);
}

static void test_negative_density(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    cvt_density *rho = density("x - 0.5");
    CHECK(rho != NULL);
    if (!rho) return;
    cvt_cl_ctx *ctx = context(rho, 0, 2);
    cellset s;
    cellset_make(&s, 3, 200, 3, 8);
    cvt_moments m;
    cvt_moments_init(&m, NULL);
    if (ctx) {
        CHECK(cvt_cl_integrate(ctx, &s.c, s.gen, 2, 0, &m) == CVT_ERR_INPUT);
        CHECK(strstr(cvt_cl_error(ctx), "cell") != NULL);
    }
    cvt_moments_free(&m);
    cellset_free(&s);
    cvt_cl_delete(ctx);
    cvt_density_delete(rho);
}

static void test_build_failure(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    cvt_cl_options o = cvt_cl_options_default();
    o.rho_source = "static real_t cvt_rho(real_t x, real_t y)\n"
                   "{ return x * undefined_name_q + y; }\n";
    cvt_cl_ctx *c = NULL;
    char why[8192];
    cvt_status s = cvt_cl_new(&o, &c, why, sizeof why);
    CHECK(s == CVT_ERR_CL);
    CHECK(c == NULL);
    CHECK_MSG(strstr(why, "CL_BUILD_PROGRAM_FAILURE") != NULL, "%s", why);
    CHECK_MSG(strstr(why, "build log") != NULL, "%s", why);
    /* the log names the culprit, and the message quotes the source */
    CHECK_MSG(strstr(why, "undefined_name_q") != NULL, "%s", why);
}

/* Child mode: try to open a context and print the status and the cause. */
static int child_no_platform(void)
{
    cvt_cl_options o = cvt_cl_options_default();
    o.rho_source = "static real_t cvt_rho(real_t x, real_t y) { return 1; }\n";
    cvt_cl_ctx *c = NULL;
    char why[1024];
    cvt_status s = cvt_cl_new(&o, &c, why, sizeof why);
    printf("%d %s\n", (int)s, why);
    cvt_cl_delete(c);
    return 0;
}

static void test_no_platform(void)
{
    char dir[] = "/tmp/cvt-no-icd-XXXXXX";
    if (!mkdtemp(dir)) SKIP("mkdtemp failed");
    int fd[2];
    if (pipe(fd) != 0) SKIP("pipe failed");
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fd[1], 1);
        close(fd[0]);
        setenv("OCL_ICD_VENDORS", dir, 1);
        execl("/proc/self/exe", "test_integrate_cl", "--child-no-platform",
              (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    char out[2048] = {0};
    size_t k = 0;
    ssize_t r;
    while (k + 1 < sizeof out && (r = read(fd[0], out + k, sizeof out - 1 - k)) > 0)
        k += (size_t)r;
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    rmdir(dir);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    CHECK_MSG(atoi(out) == CVT_ERR_CL, "child said: %s", out);
    CHECK_MSG(strstr(out, "no OpenCL platform") != NULL, "child said: %s", out);
    CHECK_MSG(strchr(out, '\n') == out + strlen(out) - 1, "not one line: %s",
              out);
    /* cvt_cl_info says the same and fails */
    cvt_status st = CVT_OK;
    char info[4096];
    cvt_cl_info(info, sizeof info, &st);
    if (st == CVT_OK) CHECK(strstr(info, "device 0:") != NULL);
}

/* Child of test_more_workers_than_cpus: prepares the environment as the
 * library does, integrates a few cells and prints the status and what
 * became of POCL_AFFINITY. */
static int child_more_workers(void)
{
    char why[1024];
    cvt_cl_env_prepare(0, why, sizeof why);
    const char *aff = getenv("POCL_AFFINITY");
    printf("%s ", aff ? aff : "unset");
    cvt_cl_options o = cvt_cl_options_default();
    o.rho_source = "static real_t cvt_rho(real_t x, real_t y) { return 1; }\n";
    cvt_cl_ctx *c = NULL;
    cvt_status s = cvt_cl_new(&o, &c, why, sizeof why);
    if (s == CVT_OK) {
        cellset cs;
        cellset_make(&cs, 3, 500, 3, 12);
        cvt_moments m;
        cvt_moments_init(&m, NULL);
        s = cvt_cl_integrate(c, &cs.c, cs.gen, 5, 0, &m);
        cvt_moments_free(&m);
        cellset_free(&cs);
    }
    printf("%d\n", (int)s);
    cvt_cl_delete(c);
    return 0;
}

/* The library pins PoCL's workers (POCL_AFFINITY=1, worker i on CPU i)
 * only when there are no more workers than CPUs: with more, PoCL 3.1
 * aborts.  A child process asks for two workers more than there are CPUs
 * and must integrate, with POCL_AFFINITY left unset. */
static void test_more_workers_than_cpus(void)
{
    if (no_device[0]) SKIP("%s", no_device);
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (ncpu <= 0) SKIP("number of CPUs unknown");
    int fd[2];
    if (pipe(fd) != 0) SKIP("pipe failed");
    pid_t pid = fork();
    if (pid == 0) {
        char v[32];
        snprintf(v, sizeof v, "%ld", ncpu + 2);
        dup2(fd[1], 1);
        close(fd[0]);
        unsetenv("POCL_AFFINITY");
        setenv("POCL_MAX_PTHREAD_COUNT", v, 1);
        execl("/proc/self/exe", "test_integrate_cl", "--child-more-workers",
              (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    char out[2048] = {0};
    size_t k = 0;
    ssize_t r;
    while (k + 1 < sizeof out && (r = read(fd[0], out + k, sizeof out - 1 - k)) > 0)
        k += (size_t)r;
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0,
              "child died (status %d), said: %s", status, out);
    CHECK_MSG(strncmp(out, "unset ", 6) == 0, "child said: %s", out);
    CHECK_MSG(atoi(out + 6) == CVT_OK, "child said: %s", out);
}

/* Decides once whether a device exists, so that tests skip with the cause. */
static void probe(void)
{
    cvt_cl_options o = cvt_cl_options_default();
    o.rho_source = "static real_t cvt_rho(real_t x, real_t y) { return 1; }\n";
    cvt_cl_ctx *c = NULL;
    char why[1024];
    cvt_status s = cvt_cl_new(&o, &c, why, sizeof why);
    if (s != CVT_OK)
        snprintf(no_device, sizeof no_device, "no usable OpenCL device: %s",
                 why);
    cvt_cl_delete(c);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--child-no-platform") == 0)
        return child_no_platform();
    if (argc > 1 && strcmp(argv[1], "--child-more-workers") == 0)
        return child_more_workers();
    probe();
    RUN(test_no_platform);
    RUN(test_build_failure);
    RUN(test_against_serial);
    RUN(test_uniform_closed_form);
    RUN(test_units_identical);
    RUN(test_order_identical);
    RUN(test_reuse);
    RUN(test_negative_density);
    RUN(test_more_workers_than_cpus);
    return harness_summary("test_integrate_cl");
}
