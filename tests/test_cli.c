/* End-to-end tests of the cvt program: exit codes, messages that say what
 * and where, outputs that are written whole or not at all, determinism.
 * The program's path comes from $CVT (make test sets it). */
#define _POSIX_C_SOURCE 200809L
#include "cvt_base.h"
#include "harness.h"

#include <stdarg.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static const char *cvt;
static char dir[256];
static char err_text[65536];

/* Runs `cvt ARGS` through the shell; returns the exit status, stderr in
 * err_text. */
static int run(const char *fmt, ...)
{
    char args[4096], cmd[8192], errf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(errf, sizeof errf, "%s/stderr.txt", dir);
    snprintf(cmd, sizeof cmd, "cd %s && %s %s > stdout.txt 2> %s", dir, cvt, args, errf);
    int st = system(cmd);
    FILE *f = fopen(errf, "r");
    size_t k = f ? fread(err_text, 1, sizeof err_text - 1, f) : 0;
    err_text[k] = 0;
    if (f) fclose(f);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

static void put(const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    fputs(text, f);
    fclose(f);
}

static char *slurp(const char *name, size_t *len)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    size_t got = fread(b, 1, (size_t)n, f);
    b[got] = 0;
    fclose(f);
    if (len) *len = got;
    return b;
}

static int exists(const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    struct stat s;
    return stat(p, &s) == 0;
}

static size_t count_lines(const char *s)
{
    size_t n = 0;
    for (; s && *s; s++) n += *s == '\n';
    return n;
}

#define EXPECT_FAIL(code, needle, ...)                                         \
    do {                                                                       \
        int rc_ = run(__VA_ARGS__);                                            \
        CHECK_MSG(rc_ == (code), "exit %d, expected %d: %s", rc_, code, err_text); \
        CHECK_MSG(strstr(err_text, needle) != NULL, "stderr lacks '%s': %s", needle, err_text); \
    } while (0)

static void test_triangulate(void)
{
    put("sq.xy", "# a square and its centre\n0 0\n1 0\n1 1\n0 1\n0.5 0.5\n");
    CHECK(run("triangulate -o sq.tri sq.xy") == 0);
    char *t = slurp("sq.tri", NULL);
    CHECK_MSG(t && count_lines(t) == 4, "sq.tri: %s", t ? t : "(missing)");
    free(t);
    CHECK(run("triangulate -o sq.msh sq.xy") == 0);
    t = slurp("sq.msh", NULL);
    CHECK(t && strncmp(t, "$MeshFormat\n4.1 0 8\n", 20) == 0);
    free(t);
    CHECK(run("triangulate -o sq.vtk sq.xy") == 0 && exists("sq.vtk"));
    CHECK(run("triangulate -o sq.svg sq.xy") == 0 && exists("sq.svg"));
    CHECK(run("triangulate --norm linf -o sqi.tri sq.xy") == 0 && exists("sqi.tri"));
    /* a Triangle .node file */
    put("sq.node", "5 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n5 0.5 0.5\n");
    CHECK(run("triangulate -o node.tri sq.node") == 0 && exists("node.tri"));
    /* random points, nothing written without -o */
    CHECK(run("triangulate --random 1000 --seed 3 --stats") == 0);
    CHECK_MSG(strstr(err_text, "points 1000") != NULL, "%s", err_text);
    /* --check, L-inf: every square searched */
    CHECK(run("triangulate --norm linf --random 3000 --check") == 0);
    CHECK_MSG(strstr(err_text, "every square is empty") != NULL, "%s", err_text);
    /* duplicates are merged and reported with their lines */
    put("dup.xy", "0 0\n1 0\n0 1\n1 0\n");
    CHECK(run("triangulate -o dup.tri dup.xy") == 0);
    CHECK_MSG(strstr(err_text, "point 3 (line 4) = point 1 (line 2)") != NULL, "%s", err_text);
}

/* Points on three vertical and three horizontal lines at the same three
 * coordinates, turned by a quarter: the set of test_dt_linf_stress.c's
 * test_gridlines_63, whose L-inf settling pass needs most of its default
 * work bounds (same generator, same numbers). */
static void put_gridlines(const char *name)
{
    cvt_rng r;
    cvt_rng_seed(&r, 1000 * 4 + 63);
    (void)cvt_rng_next(&r); /* the line count the other kinds draw */
    const size_t lines = 3 + 63 % 3, n = 1000 + 400 * (63 % 8 + 1);
    double pos[16];
    for (size_t l = 0; l < lines; l++) pos[l] = cvt_rng_uniform(&r);
    (void)cvt_rng_next(&r); /* the integer kind's side */
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    for (size_t i = 0; i < n; i++) {
        double line = pos[cvt_rng_next(&r) % lines], u = cvt_rng_uniform(&r);
        double x = i & 1 ? line : u, y = i & 1 ? u : line;
        fprintf(f, "%.17g %.17g\n", -y, x);
    }
    fclose(f);
}

/* Points on the two diagonals moved by up to 5e-13, the set of
 * test_dt_linf_stress.c's test_diagonals with seed 185, where the settling
 * pass leaves triangles holding a point that only putting points back in
 * fixes. */
static void put_diagonals(const char *name)
{
    const int seed = 185;
    const size_t n = 1000 + (size_t)(seed * 37 % 3000);
    cvt_rng r;
    cvt_rng_seed(&r, (uint64_t)seed * 100 + 4);
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    for (size_t i = 0; i < n; i++) {
        double t = cvt_rng_uniform(&r);
        double y = cvt_rng_next(&r) % 2 ? t : 1 - t;
        fprintf(f, "%.17g %.17g\n", t + 1e-12 * (cvt_rng_uniform(&r) - 0.5), y);
    }
    fclose(f);
}

/* The L-inf settling pass stopped by its bounds says so, and --check then
 * fails; with the default bounds neither, on the hardest stress set and
 * on near-diagonal points. */
static void test_linf_effort(void)
{
    put_gridlines("lines.xy");
    CHECK(run("triangulate --norm linf --linf-effort 0.01 -o cut.tri lines.xy") == 0);
    CHECK_MSG(strstr(err_text, "warning: the L-inf settling pass stopped") != NULL, "%s", err_text);
    CHECK(exists("cut.tri"));
    EXPECT_FAIL(2, "squares hold a point", "triangulate --norm linf --linf-effort 0.01 --check lines.xy");
    CHECK(run("triangulate --norm linf --check --stats lines.xy") == 0);
    CHECK_MSG(strstr(err_text, "warning") == NULL && strstr(err_text, "every square is empty") &&
                  strstr(err_text, "settling: done"),
              "%s", err_text);
    EXPECT_FAIL(1, "--linf-effort 0: give a number in (0, 1e6]",
                "triangulate --norm linf --linf-effort 0 lines.xy");
    EXPECT_FAIL(1, "--linf-effort", "triangulate --norm linf --linf-effort lots lines.xy");
    put_diagonals("diag.xy");
    CHECK(run("triangulate --norm linf --check --stats -o diag.tri diag.xy") == 0 && exists("diag.tri"));
    CHECK_MSG(strstr(err_text, "warning") == NULL && strstr(err_text, "every square is empty") &&
                  strstr(err_text, "settling: done"),
              "%s", err_text);
}

static void test_bad_points(void)
{
    put("nan.xy", "0 0\n1 0\n0 nan\n");
    EXPECT_FAIL(1, "nan.xy:3:", "triangulate -o x.tri nan.xy");
    put("garbage.xy", "0 0\n1 0\n0 1x\n");
    EXPECT_FAIL(1, "garbage.xy:3:", "triangulate -o x.tri garbage.xy");
    put("two.xy", "0 0\n1 0\n");
    EXPECT_FAIL(1, "at least 3", "triangulate two.xy");
    put("line.xy", "0 0\n1 1\n2 2\n3 3\n");
    EXPECT_FAIL(1, "collinear", "triangulate line.xy");
    EXPECT_FAIL(1, "missing.xy", "triangulate missing.xy");
    EXPECT_FAIL(1, "unknown output format", "triangulate -o x.png line.xy");
    EXPECT_FAIL(1, "unknown option", "triangulate --bogus line.xy");
    /* an existing output survives a failed run untouched */
    put("keep.tri", "precious\n");
    EXPECT_FAIL(1, "collinear", "triangulate -o keep.tri line.xy");
    char *k = slurp("keep.tri", NULL);
    CHECK(k && strcmp(k, "precious\n") == 0);
    free(k);
    /* an output into a missing directory fails cleanly */
    CHECK(run("triangulate -o nodir/x.tri sq.xy") != 0);
}

/* Gmsh itself reads the .msh files (an independent reader: the test skips
 * when gmsh is not installed; make deps installs it). */
static void test_gmsh_reads(void)
{
    if (system("command -v gmsh > /dev/null 2>&1") != 0) SKIP("gmsh is not installed");
    CHECK(run("run --size cross --iters 5 --quiet -o g.msh") == 0);
    CHECK(run("triangulate --random 500 -o t.msh") == 0);
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "cd %s && gmsh -check g.msh > gmsh1.txt 2>&1 && gmsh -check t.msh > gmsh2.txt 2>&1", dir);
    CHECK(system(cmd) == 0);
    for (int k = 1; k <= 2; k++) {
        char name[32];
        snprintf(name, sizeof name, "gmsh%d.txt", k);
        char *log = slurp(name, NULL);
        CHECK_MSG(log && strstr(log, "Done checking mesh coherence") != NULL, "%s", log ? log : "");
        CHECK_MSG(log && !strstr(log, "Warning") && !strstr(log, "Error"), "gmsh: %s", log ? log : "");
        free(log);
    }
}

static void test_voronoi(void)
{
    put("pts.xy", "0.1 0.1\n0.9 0.2\n0.5 0.8\n0.4 0.4\n");
    CHECK(run("voronoi -o pts.cells pts.xy") == 0);
    char *c = slurp("pts.cells", NULL);
    CHECK(c && count_lines(c) == 4 && strncmp(c, "0 ", 2) == 0);
    free(c);
    CHECK(run("voronoi --norm linf -o ptsi.cells pts.xy") == 0 && exists("ptsi.cells"));
    CHECK(run("voronoi --domain box:0,0,2,1 -o pts.svg pts.xy") == 0 && exists("pts.svg"));
    CHECK(run("voronoi -o pts.vtk pts.xy") == 0 && exists("pts.vtk"));
    put("out.xy", "0.1 0.1\n0.9 0.2\n# comment\n1.5 0.8\n0.4 0.4\n");
    EXPECT_FAIL(1, "out.xy:4: point (1.5, 0.80000000000000004) is outside", "voronoi out.xy");
    EXPECT_FAIL(1, "--domain", "voronoi --domain box:1,0,0,1 pts.xy");
    put("tri.poly", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n2 2 3\n3 3 1\n0\n");
    CHECK(run("voronoi --domain tri.poly --random 50 -o tri.cells") == 0);
}

static void test_run(void)
{
    CHECK(run("run --points 200 --iters 20 --quiet -o a.xy --seed 5") == 0);
    CHECK(run("run --points 200 --iters 20 --quiet -o b.xy --seed 5") == 0);
    size_t la, lb;
    char *a = slurp("a.xy", &la), *b = slurp("b.xy", &lb);
    CHECK(a && b && la == lb && memcmp(a, b, la) == 0);
    CHECK(a && count_lines(a) == 200);
    free(a);
    free(b);
    CHECK(run("run --size cross --iters 5 --norm linf -o m.msh --svg m.svg --log m.csv") == 0);
    CHECK_MSG(strstr(err_text, "iterations, Linf norm") != NULL, "%s", err_text);
    CHECK(run("run --points 300 --iters 5") == 0);
    CHECK_MSG(strstr(err_text, "E*N/|Omega|^2") != NULL, "%s", err_text);
    char *log = slurp("m.csv", NULL);
    CHECK(log && count_lines(log) == 6 && strncmp(log, "iteration,energy", 16) == 0);
    free(log);
    CHECK(exists("m.msh") && exists("m.svg"));
    CHECK(run("run --init a.xy --iters 3 --quiet -o c.cells") == 0 && exists("c.cells"));
}

/* The cells' threads change nothing: an L-inf run on 1 and on 3 threads
 * writes the same generators, and the Voronoi cells of 20000 random
 * points (enough to be shared out) are the same file. */
static void test_cell_threads(void)
{
    const char *a = "run --norm linf --size cross --points 20000 --iters 3 --quiet";
    CHECK(run("%s --cell-threads 1 -o h1.xy", a) == 0);
    CHECK(run("%s --cell-threads 3 -o h3.xy", a) == 0);
    CHECK(run("voronoi --norm linf --random 20000 -o v1.cells") == 0);
    CHECK(run("voronoi --norm linf --random 20000 --cell-threads 2 -o v2.cells") == 0);
    CHECK(run("voronoi --norm linf --random 20000 --cell-threads 0 -o v0.cells") == 0);
    const char *pairs[][2] = {{"h1.xy", "h3.xy"}, {"v1.cells", "v2.cells"}, {"v1.cells", "v0.cells"}};
    for (int k = 0; k < 3; k++) {
        size_t l1, l2;
        char *x = slurp(pairs[k][0], &l1), *y = slurp(pairs[k][1], &l2);
        CHECK_MSG(x && y && l1 == l2 && memcmp(x, y, l1) == 0, "%s and %s differ", pairs[k][0],
                  pairs[k][1]);
        free(x);
        free(y);
    }
    EXPECT_FAIL(1, "--cell-threads", "run --cell-threads -1 --points 100");
    EXPECT_FAIL(1, "--cell-threads", "voronoi --random 100 --cell-threads 65");
}

static void test_run_bad(void)
{
    EXPECT_FAIL(1, "column", "run --size '0.01 + sinn(x)'");
    EXPECT_FAIL(1, "negative", "run --density 'x - 0.5' --points 100");
    EXPECT_FAIL(1, "--density", "run --density '0' --points 100");
    EXPECT_FAIL(1, "--density", "run --density 'log(x - 0.5)' --points 100");
    EXPECT_FAIL(1, "--density", "run --density '1/(x - 0.5)' --points 100");
    EXPECT_FAIL(1, "--points", "run --points 2");
    EXPECT_FAIL(1, "--iters", "run --iters 0");
    EXPECT_FAIL(1, "not both", "run --size cross --density uniform");
    put("far.xy", "0.5 0.5\n0.2 0.2\n3 3\n");
    EXPECT_FAIL(1, "far.xy:3:", "run --init far.xy");
    EXPECT_FAIL(1, "unknown argument", "run --frobnicate");
}

static void test_opencl_switch(void)
{
    /* no OpenCL platform at all: opencl fails with a cause, auto falls back */
    setenv("OCL_ICD_VENDORS", "/nonexistent", 1);
    EXPECT_FAIL(2, "OpenCL", "run --points 100 --iters 2 --centroids opencl --quiet");
    int rc = run("run --points 100 --iters 2 --centroids auto -o auto.xy");
    CHECK_MSG(rc == 0 && strstr(err_text, "serial centroid path") != NULL, "exit %d: %s", rc, err_text);
    unsetenv("OCL_ICD_VENDORS");
    /* with a device: the number of compute units does not change a bit */
    rc = run("run --size cross --points 3000 --iters 10 --centroids opencl --threads 1 --quiet -o t1.xy");
    if (rc != 0) SKIP("no usable OpenCL device here: %s", err_text);
    CHECK(run("run --size cross --points 3000 --iters 10 --centroids opencl --threads 2 --quiet -o t2.xy") == 0);
    size_t l1, l2;
    char *a = slurp("t1.xy", &l1), *b = slurp("t2.xy", &l2);
    CHECK(a && b && l1 == l2 && memcmp(a, b, l1) == 0);
    free(a);
    free(b);
}

int main(void)
{
    cvt = getenv("CVT");
    if (!cvt) cvt = "build/cvt";
    char abs[1024];
    if (cvt[0] != '/' && getcwd(abs, sizeof abs)) {
        size_t l = strlen(abs);
        snprintf(abs + l, sizeof abs - l, "/%s", cvt);
        cvt = strdup(abs);
    }
    snprintf(dir, sizeof dir, "/tmp/cvt-cli-XXXXXX");
    if (!mkdtemp(dir)) return 1;
    RUN(test_triangulate);
    RUN(test_linf_effort);
    RUN(test_bad_points);
    RUN(test_voronoi);
    RUN(test_gmsh_reads);
    RUN(test_run);
    RUN(test_run_bad);
    RUN(test_cell_threads);
    RUN(test_opencl_switch);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    int r = harness_summary("test_cli");
    if (system(cmd) != 0) return 1;
    return r;
}
