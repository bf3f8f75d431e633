/* bench_peak: what one core of this CPU can do in double precision, scalar
 * against 128- and 256-bit vectors, and what the centroid kernel's
 * arithmetic costs at best: the bound behind the OpenCL centroid target.
 *
 * 1. Peak throughput: long runs of independent FMA, add, mul, min, and, div
 *    instructions (inline assembly, 12 independent chains), timed with the
 *    thread's CPU time, best of 5 runs; the clock comes from a chain of
 *    dependent integer adds (one a cycle).  Also an even mix of 256-bit
 *    FMA and add.
 * 2. The kernel's per-triangle arithmetic on triangles held in L1, in C:
 *    7-point rule, the "cross" density h^-4 (h = 0.01 + 0.2 min(|x-0.5|,
 *    |y-0.5|), a plain min), six weighted sums of rho, then mass, moments
 *    and L2 energy; once with 4-wide AVX2 intrinsics, the point loop
 *    unrolled, and once scalar (not vectorised), each with and without the
 *    division.  No gathers, no padding, no NaN rule for fmin: a floor for
 *    what a kernel can reach on this arithmetic, not an estimate of it.
 *
 * x86-64 only (GCC or Clang, AVX2 + FMA checked at run time); elsewhere it
 * prints that it was skipped.  Prints a markdown section.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <time.h>

static double thread_cpu(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

enum { ITERS = 2000000, RUNS = 5 };

/* seconds per dependent integer add, i.e. per cycle */
static double cycle_time(void)
{
    double t0 = thread_cpu();
    long i = ITERS * 8L;
    __asm__ volatile("1:\n\tadd $1, %%rax\n\tadd $1, %%rax\n\tadd $1, %%rax\n\t"
                     "add $1, %%rax\n\tdec %0\n\tjnz 1b"
                     : "+r"(i)
                     :
                     : "rax", "cc");
    return (thread_cpu() - t0) / (ITERS * 32.0);
}

/* 12 independent instructions "INS %14, %15, %k" a loop turn */
#define X12(ins, r)                                                           \
    ins " %%" r "14, %%" r "15, %%" r "0\n\t" ins " %%" r "14, %%" r          \
        "15, %%" r "1\n\t" ins " %%" r "14, %%" r "15, %%" r "2\n\t" ins      \
        " %%" r "14, %%" r "15, %%" r "3\n\t" ins " %%" r "14, %%" r          \
        "15, %%" r "4\n\t" ins " %%" r "14, %%" r "15, %%" r "5\n\t" ins      \
        " %%" r "14, %%" r "15, %%" r "6\n\t" ins " %%" r "14, %%" r          \
        "15, %%" r "7\n\t" ins " %%" r "14, %%" r "15, %%" r "8\n\t" ins      \
        " %%" r "14, %%" r "15, %%" r "9\n\t" ins " %%" r "14, %%" r          \
        "15, %%" r "10\n\t" ins " %%" r "14, %%" r "15, %%" r "11\n\t"
#define CLOBBER                                                               \
    "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8",    \
        "xmm9", "xmm10", "xmm11", "xmm14", "xmm15", "cc"
/* operands 1.0 and 3.0: no denormals, no special cases in the divider */
#define PROBE(name, body, turns)                                              \
    __attribute__((target("avx2,fma"))) static double name(void)             \
    {                                                                         \
        double one = 1.0, three = 3.0;                                        \
        long i = (turns);                                                     \
        double t0 = thread_cpu();                                             \
        __asm__ volatile("vbroadcastsd %1, %%ymm14\n\t"                       \
                         "vbroadcastsd %2, %%ymm15\n"                         \
                         "1:\n\t" body "dec %0\n\tjnz 1b"                     \
                         : "+r"(i)                                            \
                         : "m"(one), "m"(three)                               \
                         : CLOBBER);                                          \
        return (thread_cpu() - t0) / ((turns) * 12.0);                        \
    }
PROBE(p_fma_sd, X12("vfmadd231sd", "xmm"), ITERS)
PROBE(p_fma_128, X12("vfmadd231pd", "xmm"), ITERS)
PROBE(p_fma_256, X12("vfmadd231pd", "ymm"), ITERS)
PROBE(p_add_sd, X12("vaddsd", "xmm"), ITERS)
PROBE(p_add_256, X12("vaddpd", "ymm"), ITERS)
PROBE(p_mul_256, X12("vmulpd", "ymm"), ITERS)
PROBE(p_min_256, X12("vminpd", "ymm"), ITERS)
PROBE(p_and_256, X12("vandpd", "ymm"), ITERS)
PROBE(p_div_sd, X12("vdivsd", "xmm"), ITERS / 8)
PROBE(p_div_128, X12("vdivpd", "xmm"), ITERS / 8)
PROBE(p_div_256, X12("vdivpd", "ymm"), ITERS / 8)
PROBE(p_mix_256,
      "vfmadd231pd %%ymm14, %%ymm15, %%ymm0\n\tvaddpd %%ymm14, %%ymm15, %%ymm1\n\t"
      "vfmadd231pd %%ymm14, %%ymm15, %%ymm2\n\tvaddpd %%ymm14, %%ymm15, %%ymm3\n\t"
      "vfmadd231pd %%ymm14, %%ymm15, %%ymm4\n\tvaddpd %%ymm14, %%ymm15, %%ymm5\n\t"
      "vfmadd231pd %%ymm14, %%ymm15, %%ymm6\n\tvaddpd %%ymm14, %%ymm15, %%ymm7\n\t"
      "vfmadd231pd %%ymm14, %%ymm15, %%ymm8\n\tvaddpd %%ymm14, %%ymm15, %%ymm9\n\t"
      "vfmadd231pd %%ymm14, %%ymm15, %%ymm10\n\tvaddpd %%ymm14, %%ymm15, %%ymm11\n\t",
      ITERS)

/* ---- the kernel's arithmetic ---- */

#define NQ 7
#define NT 256 /* triangles, in L1 */
static const double Q1[NQ] = {1.0 / 3, 0.10128650732345633, 0.79742698535308731,
                              0.10128650732345633, 0.47014206410511505,
                              0.05971587178976981, 0.47014206410511505};
static const double Q2[NQ] = {1.0 / 3, 0.10128650732345633, 0.10128650732345633,
                              0.79742698535308731, 0.47014206410511505,
                              0.47014206410511505, 0.05971587178976981};
static const double QW[NQ] = {0.225, 0.12593918054482717, 0.12593918054482717,
                              0.12593918054482717, 0.13239415278850619,
                              0.13239415278850619, 0.13239415278850619};
static double tax[NT], tay[NT], tcx[NT], tcy[NT], tgx[NT], tgy[NT];
static double acc[5][NT];

#define TRI_VEC(name, RHO)                                                    \
    __attribute__((target("avx2,fma"), noinline)) static void name(int reps) \
    {                                                                         \
        const __m256d h0 = _mm256_set1_pd(0.01), h1 = _mm256_set1_pd(0.2);    \
        const __m256d half = _mm256_set1_pd(0.5), one = _mm256_set1_pd(1.0);  \
        const __m256d absm =                                                  \
            _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));   \
        for (int r = 0; r < reps; r++)                                        \
            for (int t = 0; t < NT; t += 4) {                                 \
                __m256d ax = _mm256_load_pd(tax + t), ay = _mm256_load_pd(tay + t); \
                __m256d cx = _mm256_load_pd(tcx + t), cy = _mm256_load_pd(tcy + t); \
                __m256d gx = _mm256_load_pd(tgx + t), gy = _mm256_load_pd(tgy + t); \
                __m256d s0 = _mm256_setzero_pd(), s1 = s0, s2 = s0, t11 = s0;  \
                __m256d t12 = s0, t22 = s0, lo = _mm256_set1_pd(1e300);        \
                _Pragma("GCC unroll 7") for (int q = 0; q < NQ; q++)           \
                {                                                             \
                    __m256d q1 = _mm256_set1_pd(Q1[q]), q2 = _mm256_set1_pd(Q2[q]); \
                    __m256d w = _mm256_set1_pd(QW[q]);                        \
                    __m256d x = _mm256_fmadd_pd(q2, cx, _mm256_fmadd_pd(q1, ax, gx)); \
                    __m256d y = _mm256_fmadd_pd(q2, cy, _mm256_fmadd_pd(q1, ay, gy)); \
                    __m256d u = _mm256_and_pd(_mm256_sub_pd(x, half), absm);  \
                    __m256d v = _mm256_and_pd(_mm256_sub_pd(y, half), absm);  \
                    __m256d h = _mm256_fmadd_pd(h1, _mm256_min_pd(u, v), h0); \
                    h = _mm256_mul_pd(h, h);                                  \
                    h = _mm256_mul_pd(h, h);                                  \
                    __m256d rho = RHO;                                        \
                    lo = _mm256_min_pd(rho, lo);                              \
                    s0 = _mm256_fmadd_pd(w, rho, s0);                         \
                    s1 = _mm256_fmadd_pd(_mm256_mul_pd(w, q1), rho, s1);      \
                    s2 = _mm256_fmadd_pd(_mm256_mul_pd(w, q2), rho, s2);      \
                    t11 = _mm256_fmadd_pd(_mm256_mul_pd(w, _mm256_mul_pd(q1, q1)), rho, t11); \
                    t12 = _mm256_fmadd_pd(_mm256_mul_pd(w, _mm256_mul_pd(q1, q2)), rho, t12); \
                    t22 = _mm256_fmadd_pd(_mm256_mul_pd(w, _mm256_mul_pd(q2, q2)), rho, t22); \
                }                                                             \
                __m256d area = _mm256_mul_pd(                                 \
                    _mm256_set1_pd(0.5),                                      \
                    _mm256_fmsub_pd(ax, cy, _mm256_mul_pd(ay, cx)));          \
                __m256d mxr = _mm256_fmadd_pd(s1, ax, _mm256_mul_pd(s2, cx)); \
                __m256d myr = _mm256_fmadd_pd(s1, ay, _mm256_mul_pd(s2, cy)); \
                __m256d t2 = _mm256_add_pd(t12, t12);                         \
                __m256d e = _mm256_fmadd_pd(                                  \
                    t11, _mm256_fmadd_pd(ax, ax, _mm256_mul_pd(ay, ay)),      \
                    _mm256_fmadd_pd(                                          \
                        t2, _mm256_fmadd_pd(ax, cx, _mm256_mul_pd(ay, cy)),   \
                        _mm256_mul_pd(t22, _mm256_fmadd_pd(                   \
                                               cx, cx, _mm256_mul_pd(cy, cy))))); \
                __m256d o[5] = {s0, mxr, myr, e, lo};                         \
                for (int k = 0; k < 4; k++)                                   \
                    _mm256_store_pd(acc[k] + t,                               \
                                    _mm256_fmadd_pd(area, o[k],               \
                                                    _mm256_load_pd(acc[k] + t))); \
                _mm256_store_pd(acc[4] + t,                                   \
                                _mm256_min_pd(o[4], _mm256_load_pd(acc[4] + t))); \
            }                                                                 \
    }
TRI_VEC(tri_vec_div, _mm256_div_pd(one, h))
TRI_VEC(tri_vec_nodiv, _mm256_mul_pd(one, h))

#define TRI_SCALAR(name, RHO)                                                 \
    __attribute__((target("fma"), optimize("no-tree-vectorize"), noinline))  \
    static void name(int reps)                                                \
    {                                                                         \
        for (int r = 0; r < reps; r++)                                        \
            for (int t = 0; t < NT; t++) {                                    \
                double ax = tax[t], ay = tay[t], cx = tcx[t], cy = tcy[t];    \
                double s0 = 0, s1 = 0, s2 = 0, t11 = 0, t12 = 0, t22 = 0;     \
                double lo = 1e300;                                            \
                _Pragma("GCC unroll 7") for (int q = 0; q < NQ; q++)           \
                {                                                             \
                    double x = fma(Q2[q], cx, fma(Q1[q], ax, tgx[t]));        \
                    double y = fma(Q2[q], cy, fma(Q1[q], ay, tgy[t]));        \
                    double u = fabs(x - 0.5), v = fabs(y - 0.5);              \
                    double h = fma(0.2, u < v ? u : v, 0.01);                 \
                    h *= h;                                                   \
                    h *= h;                                                   \
                    double rho = RHO, w = QW[q];                              \
                    lo = rho < lo ? rho : lo;                                 \
                    s0 = fma(w, rho, s0);                                     \
                    s1 = fma(w * Q1[q], rho, s1);                             \
                    s2 = fma(w * Q2[q], rho, s2);                             \
                    t11 = fma(w * Q1[q] * Q1[q], rho, t11);                   \
                    t12 = fma(w * Q1[q] * Q2[q], rho, t12);                   \
                    t22 = fma(w * Q2[q] * Q2[q], rho, t22);                   \
                }                                                             \
                double area = 0.5 * (ax * cy - ay * cx);                      \
                acc[0][t] += area * s0;                                       \
                acc[1][t] += area * (s1 * ax + s2 * cx);                      \
                acc[2][t] += area * (s1 * ay + s2 * cy);                      \
                acc[3][t] += area * (t11 * (ax * ax + ay * ay) +              \
                                     2 * t12 * (ax * cx + ay * cy) +          \
                                     t22 * (cx * cx + cy * cy));              \
                acc[4][t] = lo < acc[4][t] ? lo : acc[4][t];                  \
            }                                                                 \
    }
TRI_SCALAR(tri_scalar_div, 1.0 / h)
TRI_SCALAR(tri_scalar_nodiv, h)

/* best seconds per triangle of RUNS runs of fn(reps) */
static double per_triangle(void (*fn)(int), int reps)
{
    double best = 1e30;
    for (int k = 0; k < RUNS; k++) {
        double t0 = thread_cpu();
        fn(reps);
        double t = thread_cpu() - t0;
        if (t < best) best = t;
    }
    return best / ((double)reps * NT);
}

int main(void)
{
    printf("## Peak double throughput of one core (bench_peak)\n\n");
    __builtin_cpu_init();
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
        printf("Skipped: this CPU has no AVX2 + FMA.\n\n");
        return 0;
    }
    double cyc = 1e30;
    for (int k = 0; k < RUNS; k++) {
        double c = cycle_time();
        if (c < cyc) cyc = c;
    }
    printf("Thread CPU time, best of %d runs; clock %.2f GHz (a chain of dependent "
           "integer adds, one a cycle).  Reciprocal throughput of independent "
           "instructions:\n\n| instruction | lanes | cycles | cycles a lane |\n"
           "|---|---:|---:|---:|\n", RUNS, 1e-9 / cyc);
    struct { const char *name; int lanes; double (*fn)(void); } p[] = {
        {"vfmadd231sd (scalar FMA)", 1, p_fma_sd}, {"vfmadd231pd xmm", 2, p_fma_128},
        {"vfmadd231pd ymm", 4, p_fma_256},         {"vaddsd", 1, p_add_sd},
        {"vaddpd ymm", 4, p_add_256},              {"vmulpd ymm", 4, p_mul_256},
        {"vminpd ymm", 4, p_min_256},              {"vandpd ymm", 4, p_and_256},
        {"vdivsd", 1, p_div_sd},                   {"vdivpd xmm", 2, p_div_128},
        {"vdivpd ymm", 4, p_div_256},
        {"vfmadd231pd + vaddpd ymm, 1:1", 4, p_mix_256}};
    for (size_t k = 0; k < sizeof p / sizeof p[0]; k++) {
        double best = 1e30;
        for (int r = 0; r < RUNS; r++) {
            double t = p[k].fn();
            if (t < best) best = t;
        }
        printf("| %s | %d | %.2f | %.3f |\n", p[k].name, p[k].lanes, best / cyc,
               best / cyc / p[k].lanes);
    }

    for (int t = 0; t < NT; t++) {
        tax[t] = 1e-3 * (t % 7 + 1);
        tay[t] = 1.3e-3 * (t % 5);
        tcx[t] = -1.1e-3 * (t % 3);
        tcy[t] = 0.9e-3 * (t % 11 + 1);
        tgx[t] = 0.3 + 1e-3 * t;
        tgy[t] = 0.6 - 1e-3 * t;
        acc[4][t] = 1e300;
    }
    int reps = 4000;
    double vd = per_triangle(tri_vec_div, reps), vn = per_triangle(tri_vec_nodiv, reps);
    double sd = per_triangle(tri_scalar_div, reps / 2);
    double sn = per_triangle(tri_scalar_nodiv, reps / 2);
    printf("\nThe centroid kernel's arithmetic for one fan triangle and one cell "
           "(7-point rule, density \"cross\" = h^-4 with a plain min, six sums, "
           "moments), triangles in L1, no gathers or padding:\n\n"
           "| code | cycles a triangle | ns a 6-triangle cell | without the division |\n"
           "|---|---:|---:|---:|\n"
           "| AVX2, 4 cells a vector | %.1f | %.1f | %.1f ns |\n"
           "| scalar | %.1f | %.1f | %.1f ns |\n\n",
           vd / cyc, 6e9 * vd, 6e9 * vn, sd / cyc, 6e9 * sd, 6e9 * sn);
    printf("4-wide AVX2 over scalar: %.2fx for this arithmetic (checksum %.6g).\n\n",
           sd / vd, acc[0][5] + acc[3][9] + acc[4][2]);
    return 0;
}
#else
int main(void)
{
    (void)thread_cpu;
    printf("## Peak double throughput of one core (bench_peak)\n\n"
           "Skipped: x86-64 with GCC or Clang only.\n\n");
    return 0;
}
#endif
