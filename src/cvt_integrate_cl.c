/* cvt_integrate_cl: see cvt_integrate_cl.h.
 *
 * Every OpenCL call goes through CL_CALL or CL_MAKE, which on failure write
 * "<function>: <error name> (<code>)" into ctx->err and return CVT_ERR_CL.
 * Buffers that wrap the caller's arrays are kept between calls and made
 * again only when a pointer changes or a size outgrows them.
 */
#define _GNU_SOURCE /* sched_getaffinity */
#define CL_TARGET_OPENCL_VERSION 120
#include "cvt_integrate_cl.h"

#include <CL/cl.h>
#include <ctype.h>
#include <errno.h>
#include <sched.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cvt_cl_layout.h"
#include "cvt_kernels_gen.h"

#ifndef CL_PLATFORM_NOT_FOUND_KHR
#define CL_PLATFORM_NOT_FOUND_KHR -1001
#endif

/* A cl_mem around host memory we do not own (or own elsewhere). */
typedef struct hbuf {
    const void *p;
    size_t bytes;
    cl_mem m;
} hbuf;

enum { B_START, B_VX, B_VY, B_GEN, B_MASS, B_MX, B_MY, B_E2, B_EINF, N_BUF };

struct cvt_cl_ctx {
    const cvt_allocator *alloc;
    int uniform;          /* the density is a constant */
    cl_platform_id platform;
    cl_device_id device;  /* the root device */
    cl_device_id sub;     /* the sub-device used, or NULL (root device) */
    cl_context context;
    cl_command_queue queue;
    cl_program program;
    cl_kernel kernel;
    cl_mem bad;           /* one uint, device-owned */
    int degree;           /* degree the kernel was built for, 0 = none */
    int units;
    int order_by_count;
    int rho_scalar;       /* the density needed CVT_RHO_SCALAR */
    int w;                /* cells a block in the built kernel (CVT_CL_W) */
    int w_l2, w_linf;     /* the width for each kind of call */
    char *rho_src;        /* owned copy of the density's OpenCL source */
    char *rho_text;       /* owned copy of the expression (for messages) */
    hbuf buf[N_BUF];
    cl_uint bad_init;     /* CVT_CL_NO_CELL, the source of bad's reset */
    cl_uint bad_value;    /* read back after the kernel */
    double dummy;         /* einf when it is not wanted */
    cvt_cl_timing timing;
    char name[320];
    char err[4096];
};

/* --- errors --------------------------------------------------------------- */

static const char *cl_err_name(cl_int e)
{
    switch (e) {
#define N(x) case x: return #x;
    N(CL_SUCCESS) N(CL_DEVICE_NOT_FOUND) N(CL_DEVICE_NOT_AVAILABLE)
    N(CL_COMPILER_NOT_AVAILABLE) N(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    N(CL_OUT_OF_RESOURCES) N(CL_OUT_OF_HOST_MEMORY)
    N(CL_PROFILING_INFO_NOT_AVAILABLE) N(CL_MEM_COPY_OVERLAP)
    N(CL_IMAGE_FORMAT_MISMATCH) N(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    N(CL_BUILD_PROGRAM_FAILURE) N(CL_MAP_FAILURE)
    N(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    N(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    N(CL_COMPILE_PROGRAM_FAILURE) N(CL_LINKER_NOT_AVAILABLE)
    N(CL_LINK_PROGRAM_FAILURE) N(CL_DEVICE_PARTITION_FAILED)
    N(CL_KERNEL_ARG_INFO_NOT_AVAILABLE) N(CL_INVALID_VALUE)
    N(CL_INVALID_DEVICE_TYPE) N(CL_INVALID_PLATFORM) N(CL_INVALID_DEVICE)
    N(CL_INVALID_CONTEXT) N(CL_INVALID_QUEUE_PROPERTIES)
    N(CL_INVALID_COMMAND_QUEUE) N(CL_INVALID_HOST_PTR)
    N(CL_INVALID_MEM_OBJECT) N(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    N(CL_INVALID_IMAGE_SIZE) N(CL_INVALID_SAMPLER) N(CL_INVALID_BINARY)
    N(CL_INVALID_BUILD_OPTIONS) N(CL_INVALID_PROGRAM)
    N(CL_INVALID_PROGRAM_EXECUTABLE) N(CL_INVALID_KERNEL_NAME)
    N(CL_INVALID_KERNEL_DEFINITION) N(CL_INVALID_KERNEL)
    N(CL_INVALID_ARG_INDEX) N(CL_INVALID_ARG_VALUE) N(CL_INVALID_ARG_SIZE)
    N(CL_INVALID_KERNEL_ARGS) N(CL_INVALID_WORK_DIMENSION)
    N(CL_INVALID_WORK_GROUP_SIZE) N(CL_INVALID_WORK_ITEM_SIZE)
    N(CL_INVALID_GLOBAL_OFFSET) N(CL_INVALID_EVENT_WAIT_LIST)
    N(CL_INVALID_EVENT) N(CL_INVALID_OPERATION) N(CL_INVALID_GL_OBJECT)
    N(CL_INVALID_BUFFER_SIZE) N(CL_INVALID_MIP_LEVEL)
    N(CL_INVALID_GLOBAL_WORK_SIZE) N(CL_INVALID_PROPERTY)
    N(CL_INVALID_IMAGE_DESCRIPTOR) N(CL_INVALID_COMPILER_OPTIONS)
    N(CL_INVALID_LINKER_OPTIONS) N(CL_INVALID_DEVICE_PARTITION_COUNT)
    N(CL_PLATFORM_NOT_FOUND_KHR)
#undef N
    }
    return "unknown OpenCL error";
}

static cvt_status fail(cvt_cl_ctx *c, cvt_status s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->err, sizeof c->err, fmt, ap);
    va_end(ap);
    return s;
}

static cvt_status cl_fail(cvt_cl_ctx *c, const char *fn, cl_int e)
{
    return fail(c, CVT_ERR_CL, "%s: %s (%d)", fn, cl_err_name(e), (int)e);
}

#define CL_CALL(c, fn, ...)                                                   \
    do {                                                                      \
        cl_int cl_e_ = fn(__VA_ARGS__);                                       \
        if (cl_e_ != CL_SUCCESS) return cl_fail((c), #fn, cl_e_);             \
    } while (0)

/* For the calls that return an object and report through errcode_ret. */
#define CL_MAKE(c, var, fn, ...)                                              \
    do {                                                                      \
        cl_int cl_e_ = CL_SUCCESS;                                            \
        (var) = fn(__VA_ARGS__, &cl_e_);                                      \
        if (cl_e_ != CL_SUCCESS) return cl_fail((c), #fn, cl_e_);             \
    } while (0)

/* --- environment ---------------------------------------------------------- */

static int writable_dir(const char *dir)
{
    /* mkdir -p for the last two components ($HOME/.cache/cvt-pocl). */
    char tmp[1024];
    if (snprintf(tmp, sizeof tmp, "%s", dir) >= (int)sizeof tmp) return 0;
    for (char *p = tmp + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        mkdir(tmp, 0700);
        *p = '/';
    }
    if (mkdir(tmp, 0700) != 0 && errno != EEXIST) return 0;
    return access(tmp, W_OK | X_OK) == 0;
}

static long env_long(const char *name)
{
    const char *v = getenv(name);
    return v && *v ? strtol(v, NULL, 10) : 0;
}

/* Whether PoCL's workers can be pinned, worker i to CPU i: this process
 * may run on every online CPU (numbered 0..n-1), and PoCL will not start
 * more workers than there are CPUs (with POCL_MAX_PTHREAD_COUNT=4 on 2
 * CPUs and POCL_AFFINITY=1, PoCL 3.1 aborts: "PTHREAD ERROR in
 * pocl_pthread_driver_thread(): Invalid argument"). */
static int can_pin_workers(void)
{
    cpu_set_t set;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    CPU_ZERO(&set);
    if (n <= 0 || n > CPU_SETSIZE || sched_getaffinity(0, sizeof set, &set))
        return 0;
    for (long i = 0; i < n; i++)
        if (!CPU_ISSET((int)i, &set)) return 0;
    return env_long("POCL_MAX_PTHREAD_COUNT") <= n &&
           env_long("POCL_PTHREAD_MIN_THREADS") <= n;
}

cvt_status cvt_cl_env_prepare(int n_units, char *why, size_t why_len)
{
    if (why && why_len) why[0] = 0;
    if (n_units > 0) {
        char v[32];
        snprintf(v, sizeof v, "%d", n_units);
        setenv("POCL_MAX_PTHREAD_COUNT", v, 0);
    }
    /* PoCL's worker threads sleep between launches.  The host thread,
     * still running on one CPU when it starts a launch, wakes them all onto
     * the other, idle one, and Linux moves one back only at a later load
     * balance, 4-10 ms on: a launch of 10 ms ran on one CPU for most of its
     * time (bench_scaling, 1e5 cells; a perf trace of sched_switch shows
     * it).  Worker i pinned to CPU i (PoCL's POCL_AFFINITY) cannot be
     * stacked like that.  Only where it is safe (can_pin_workers), and a
     * user's own setting wins. */
    if (can_pin_workers()) setenv("POCL_AFFINITY", "1", 0);
    if (getenv("POCL_CACHE_DIR")) return CVT_OK;
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    const char *tmpd = getenv("TMPDIR");
    char cand[4][1024];
    int nc = 0;
    unsigned uid = (unsigned)getuid();
    if (xdg && *xdg) snprintf(cand[nc++], sizeof cand[0], "%s/cvt-pocl", xdg);
    if (home && *home)
        snprintf(cand[nc++], sizeof cand[0], "%s/.cache/cvt-pocl", home);
    if (tmpd && *tmpd)
        snprintf(cand[nc++], sizeof cand[0], "%s/cvt-pocl-%u", tmpd, uid);
    snprintf(cand[nc++], sizeof cand[0], "/tmp/cvt-pocl-%u", uid);
    for (int i = 0; i < nc; i++)
        if (writable_dir(cand[i])) {
            setenv("POCL_CACHE_DIR", cand[i], 0);
            return CVT_OK;
        }
    if (why && why_len)
        snprintf(why, why_len,
                 "no writable directory for PoCL's kernel cache (tried "
                 "$XDG_CACHE_HOME, $HOME/.cache, $TMPDIR, /tmp); set "
                 "POCL_CACHE_DIR to one");
    return CVT_ERR_IO;
}

/* --- device choice -------------------------------------------------------- */

static void dev_str(cl_device_id d, cl_device_info what, char *buf, size_t cap)
{
    buf[0] = 0;
    if (clGetDeviceInfo(d, what, cap, buf, NULL) != CL_SUCCESS) buf[0] = 0;
    buf[cap - 1] = 0;
}

static void plat_name(cl_platform_id p, char *buf, size_t cap)
{
    buf[0] = 0;
    if (clGetPlatformInfo(p, CL_PLATFORM_NAME, cap, buf, NULL) != CL_SUCCESS)
        buf[0] = 0;
    buf[cap - 1] = 0;
}

static int has_fp64(cl_device_id d)
{
    cl_device_fp_config fp = 0;
    if (clGetDeviceInfo(d, CL_DEVICE_DOUBLE_FP_CONFIG, sizeof fp, &fp, NULL) !=
        CL_SUCCESS)
        return 0;
    return fp != 0;
}

static int icontains(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (; *hay; hay++) {
        size_t i = 0;
        while (i < n && hay[i] &&
               tolower((unsigned char)hay[i]) == tolower((unsigned char)needle[i]))
            i++;
        if (i == n) return 1;
    }
    return n == 0;
}

enum { MAX_PLAT = 16, MAX_DEV = 64 };

/* Platforms, with a one-line cause in c->err when there are none. */
static cvt_status get_platforms(cvt_cl_ctx *c, cl_platform_id *plat,
                                cl_uint *np)
{
    cl_int e = clGetPlatformIDs(MAX_PLAT, plat, np);
    if (e == CL_PLATFORM_NOT_FOUND_KHR || (e == CL_SUCCESS && *np == 0))
        return fail(c, CVT_ERR_CL,
                    "no OpenCL platform found (clGetPlatformIDs: "
                    "CL_PLATFORM_NOT_FOUND_KHR (-1001)); install an OpenCL "
                    "driver, e.g. the Debian package pocl-opencl-icd");
    if (e != CL_SUCCESS) return cl_fail(c, "clGetPlatformIDs", e);
    if (*np > MAX_PLAT) *np = MAX_PLAT;
    return CVT_OK;
}

static cl_uint get_devices(cl_platform_id p, cl_device_id *dev)
{
    cl_uint nd = 0;
    if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, MAX_DEV, dev, &nd) != CL_SUCCESS)
        return 0;
    return nd > MAX_DEV ? MAX_DEV : nd;
}

static int all_digits(const char *s)
{
    if (!*s) return 0;
    for (; *s; s++)
        if (!isdigit((unsigned char)*s)) return 0;
    return 1;
}

static cvt_status choose_device(cvt_cl_ctx *c, const char *want)
{
    cl_platform_id plat[MAX_PLAT];
    cl_uint np = 0;
    CVT_TRY(get_platforms(c, plat, &np));
    int index = all_digits(want) ? atoi(want) : -1, seen = 0, any_dev = 0,
        matched = 0;
    for (cl_uint p = 0; p < np; p++) {
        cl_device_id dev[MAX_DEV];
        cl_uint nd = get_devices(plat[p], dev);
        char pn[128];
        plat_name(plat[p], pn, sizeof pn);
        for (cl_uint d = 0; d < nd; d++, seen++) {
            char dn[160], full[320];
            any_dev = 1;
            dev_str(dev[d], CL_DEVICE_NAME, dn, sizeof dn);
            snprintf(full, sizeof full, "%s / %s", pn, dn);
            int ok = index >= 0 ? seen == index : icontains(full, want);
            if (!ok) continue;
            matched = 1;
            if (!has_fp64(dev[d])) {
                if (*want) /* asked for by name: say why it is refused */
                    return fail(c, CVT_ERR_CL,
                                "OpenCL device \"%s\" has no double "
                                "precision (cl_khr_fp64)", full);
                continue;
            }
            c->platform = plat[p];
            c->device = dev[d];
            snprintf(c->name, sizeof c->name, "%s", full);
            return CVT_OK;
        }
    }
    if (!any_dev) {
        const char *cache = getenv("POCL_CACHE_DIR");
        int bad_cache = cache && access(cache, W_OK | X_OK) != 0;
        return fail(c, CVT_ERR_CL,
                    "no OpenCL device found (clGetDeviceIDs: "
                    "CL_DEVICE_NOT_FOUND (-1))%s%s%s",
                    bad_cache ? "; PoCL's cache directory POCL_CACHE_DIR=" : "",
                    bad_cache ? cache : "",
                    bad_cache ? " is not writable, which PoCL reports as no "
                                "device" : "");
    }
    if (*want && !matched)
        return fail(c, CVT_ERR_CL,
                    "no OpenCL device matches \"%s\" (see `cvt info`)", want);
    return fail(c, CVT_ERR_CL,
                "no OpenCL device with double precision (cl_khr_fp64)");
}

/* A sub-device of n compute units, by counts or else equally. */
static cvt_status make_subdevice(cvt_cl_ctx *c, int n)
{
    cl_device_partition_property sup[8] = {0};
    size_t got = 0;
    CL_CALL(c, clGetDeviceInfo, c->device, CL_DEVICE_PARTITION_PROPERTIES,
            sizeof sup, sup, &got);
    int by_counts = 0, equally = 0;
    for (size_t i = 0; i < got / sizeof sup[0]; i++) {
        if (sup[i] == CL_DEVICE_PARTITION_BY_COUNTS) by_counts = 1;
        if (sup[i] == CL_DEVICE_PARTITION_EQUALLY) equally = 1;
    }
    cl_device_partition_property props[4];
    if (by_counts) {
        props[0] = CL_DEVICE_PARTITION_BY_COUNTS;
        props[1] = n;
        props[2] = CL_DEVICE_PARTITION_BY_COUNTS_LIST_END;
        props[3] = 0;
    } else if (equally) {
        props[0] = CL_DEVICE_PARTITION_EQUALLY;
        props[1] = n;
        props[2] = 0;
    } else {
        return fail(c, CVT_ERR_CL,
                    "OpenCL device \"%s\" cannot be split into %d compute "
                    "units (no device fission); start the program with "
                    "POCL_MAX_PTHREAD_COUNT=%d instead", c->name, n, n);
    }
    cl_uint ns = 0;
    CL_CALL(c, clCreateSubDevices, c->device, props, 0, NULL, &ns);
    if (ns == 0) return cl_fail(c, "clCreateSubDevices", CL_DEVICE_PARTITION_FAILED);
    cl_device_id subs[MAX_DEV];
    if (ns > MAX_DEV) ns = MAX_DEV;
    CL_CALL(c, clCreateSubDevices, c->device, props, ns, subs, NULL);
    for (cl_uint i = 1; i < ns; i++) clReleaseDevice(subs[i]);
    c->sub = subs[0];
    return CVT_OK;
}

/* --- program -------------------------------------------------------------- */

static cvt_status build_log(cvt_cl_ctx *c, cl_device_id dev, const char *head)
{
    size_t len = 0, off;
    off = (size_t)snprintf(c->err, sizeof c->err,
                           "%s\ndensity: %s\nbuild log:\n", head,
                           c->rho_text);
    if (off >= sizeof c->err) return CVT_ERR_CL;
    if (clGetProgramBuildInfo(c->program, dev, CL_PROGRAM_BUILD_LOG, 0, NULL,
                              &len) == CL_SUCCESS && len > 0) {
        size_t room = sizeof c->err - off;
        char *log = cvt_alloc(c->alloc, len + 1);
        if (log &&
            clGetProgramBuildInfo(c->program, dev, CL_PROGRAM_BUILD_LOG, len,
                                  log, NULL) == CL_SUCCESS) {
            log[len] = 0;
            snprintf(c->err + off, room, "%s", log);
        }
        cvt_free(c->alloc, log);
    }
    return CVT_ERR_CL;
}

static void release_program(cvt_cl_ctx *c)
{
    if (c->kernel) clReleaseKernel(c->kernel);
    if (c->program) clReleaseProgram(c->program);
    c->kernel = NULL;
    c->program = NULL;
    c->degree = 0;
}

/* The rule as __constant arrays, exact (hexadecimal) literals. */
static cvt_status rule_source(cvt_cl_ctx *c, int degree, char **out)
{
    size_t np = 0;
    const double *bary = NULL, *w = NULL;
    if (cvt_quadrature_rule(degree, &np, &bary, &w) != CVT_OK || np == 0)
        return fail(c, CVT_ERR_INPUT, "no quadrature rule of degree %d",
                    degree);
    size_t cap = 400 + np * 8 * 40;
    char *s = cvt_alloc(c->alloc, cap);
    if (!s) return CVT_ERR_NOMEM;
    size_t k = (size_t)snprintf(s, cap, "#define CVT_Q_N %zu\n", np);
    const char *names[3] = {"cvt_q1", "cvt_q2", "cvt_qw"};
    for (int a = 0; a < 3; a++) {
        k += (size_t)snprintf(s + k, cap - k, "__constant double %s[%zu] = {",
                              names[a], np);
        for (size_t i = 0; i < np; i++) {
            double l1 = bary[3 * i + 1], l2 = bary[3 * i + 2], wi = w[i];
            double v[3] = {l1, l2, wi};
            k += (size_t)snprintf(s + k, cap - k, "%s%a", i ? ", " : "", v[a]);
        }
        k += (size_t)snprintf(s + k, cap - k, "};\n");
    }
    *out = s;
    return CVT_OK;
}

static cvt_status try_build(cvt_cl_ctx *c, const char *rule, int scalar_rho,
                            cl_int *build_err)
{
    cl_device_id dev = c->sub ? c->sub : c->device;
    const char *src[4] = {cvt_src_cvt_types_cl, rule, c->rho_src,
                          cvt_src_cvt_moments_cl};
    char opts[512];
    snprintf(opts, sizeof opts,
             "-cl-std=CL1.2 -w -DCVT_CL_W=%d -DCVT_CL_NO_CELL=%uu "
             "-DCVT_CL_GROUP=%d -DCVT_CL_KEYS=%d%s", c->w,
             (unsigned)CVT_CL_NO_CELL, CVT_CL_GROUP, CVT_CL_KEYS,
             scalar_rho ? " -DCVT_RHO_SCALAR" : "");
    CL_MAKE(c, c->program, clCreateProgramWithSource, c->context, 4, src,
            NULL);
    *build_err = clBuildProgram(c->program, 1, &dev, opts, NULL, NULL);
    if (*build_err != CL_SUCCESS) return CVT_ERR_CL;
    CL_MAKE(c, c->kernel, clCreateKernel, c->program, "cvt_moments");
    return CVT_OK;
}

static cvt_status build(cvt_cl_ctx *c, int degree)
{
    release_program(c);
    char *rule = NULL;
    CVT_TRY(rule_source(c, degree, &rule));
    cl_int e = CL_SUCCESS;
    cvt_status s = try_build(c, rule, 0, &e);
    if (s != CVT_OK && e == CL_BUILD_PROGRAM_FAILURE) {
        /* The density may call a builtin that has no vector overload: build
         * it over scalars and call it once per lane. */
        release_program(c);
        s = try_build(c, rule, 1, &e);
        c->rho_scalar = 1;
    } else {
        c->rho_scalar = 0;
    }
    cvt_free(c->alloc, rule);
    if (s != CVT_OK && e != CL_SUCCESS) {
        char head[128];
        snprintf(head, sizeof head, "clBuildProgram: %s (%d)", cl_err_name(e),
                 (int)e);
        s = build_log(c, c->sub ? c->sub : c->device, head);
    }
    if (s != CVT_OK) {
        release_program(c);
        return s;
    }
    c->degree = degree;
    return CVT_OK;
}

/* --- lifetime ------------------------------------------------------------- */

cvt_cl_options cvt_cl_options_default(void)
{
    cvt_cl_options o;
    memset(&o, 0, sizeof o);
    o.degree = 5;
    o.order_by_count = 1;
    return o;
}

static char *dup_str(const cvt_allocator *a, const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = cvt_alloc(a, n);
    if (d) memcpy(d, s, n);
    return d;
}

static cvt_status init(cvt_cl_ctx *c, const cvt_cl_options *o)
{
    if (!o->rho && !o->rho_source)
        return fail(c, CVT_ERR_INPUT, "no density given to the OpenCL backend");
    if (o->n_units < 0)
        return fail(c, CVT_ERR_INPUT, "negative number of compute units");
    c->uniform = !o->rho_source && cvt_density_is_uniform(o->rho);
    if (o->rho_source) {
        c->rho_src = dup_str(c->alloc, o->rho_source);
    } else {
        size_t len = cvt_density_cl_source(o->rho, NULL, 0);
        c->rho_src = cvt_alloc(c->alloc, len + 1);
        if (c->rho_src) cvt_density_cl_source(o->rho, c->rho_src, len + 1);
    }
    if (!c->rho_src) return CVT_ERR_NOMEM;
    c->rho_text = dup_str(c->alloc, o->rho_source ? o->rho_source
                                                  : cvt_density_text(o->rho));
    if (!c->rho_text) return CVT_ERR_NOMEM;

    char why[256];
    if (cvt_cl_env_prepare(0, why, sizeof why) != CVT_OK) {
        /* Not fatal by itself: the device query below fails and says so. */
    }
    const char *want = o->device ? o->device : getenv("CVT_CL_DEVICE");
    CVT_TRY(choose_device(c, want ? want : ""));

    cl_uint cu = 0;
    CL_CALL(c, clGetDeviceInfo, c->device, CL_DEVICE_MAX_COMPUTE_UNITS,
            sizeof cu, &cu, NULL);
    if (o->n_units > (int)cu)
        return fail(c, CVT_ERR_INPUT,
                    "%d compute units asked for, device \"%s\" has %u",
                    o->n_units, c->name, (unsigned)cu);
    c->units = (int)cu;
    if (o->n_units > 0 && o->n_units < (int)cu) {
        CVT_TRY(make_subdevice(c, o->n_units));
        c->units = o->n_units;
    }
    size_t nl = strlen(c->name);
    snprintf(c->name + nl, sizeof c->name - nl, ", %d compute unit%s",
             c->units, c->units == 1 ? "" : "s");

    /* Lanes a block: the device's native double vector width, 4 or 8.  On
     * AVX2 (native width 4) double8 doubles the register pressure of the
     * unrolled point loop and ran 15% slower; on AVX-512 double8 was the
     * fastest layout (bench_centroids).  With the L-inf energy the wedge
     * triangles run for a block when any of its lanes is cut, and fewer
     * lanes waste less: on AVX2, worker CPU a cell (1e5 L-inf cells of the
     * cross field, 14 vertices) 592 ns with double2, 665 with double4, 880
     * with double8; L2 cells 173, 156, 183 ns.  The kernel is rebuilt when
     * a call needs the other width (an L-inf run's first call). */
    cl_uint nw = 0;
    CL_CALL(c, clGetDeviceInfo, c->device, CL_DEVICE_NATIVE_VECTOR_WIDTH_DOUBLE,
            sizeof nw, &nw, NULL);
    c->w_l2 = nw >= 8 ? 8 : 4;
    c->w_linf = c->w_l2 == 4 ? 2 : c->w_l2;
#ifdef CVT_CL_W
    c->w_l2 = c->w_linf = CVT_CL_W; /* forced, for measurements */
#endif
    c->w = c->w_l2;

    cl_device_id dev = c->sub ? c->sub : c->device;
    cl_context_properties cp[3] = {CL_CONTEXT_PLATFORM,
                                   (cl_context_properties)c->platform, 0};
    CL_MAKE(c, c->context, clCreateContext, cp, 1, &dev, NULL, NULL);
    CL_MAKE(c, c->queue, clCreateCommandQueue, c->context, dev, 0);
    CL_MAKE(c, c->bad, clCreateBuffer, c->context, CL_MEM_READ_WRITE,
            sizeof(cl_uint), NULL);
    int d0 = o->degree > 0 ? o->degree : 5;
    return build(c, c->uniform && d0 < 2 ? 2 : d0);
}

cvt_status cvt_cl_new(const cvt_cl_options *opt, cvt_cl_ctx **out, char *why,
                      size_t why_len)
{
    cvt_cl_options def = cvt_cl_options_default();
    const cvt_cl_options *o = opt ? opt : &def;
    *out = NULL;
    if (why && why_len) why[0] = 0;
    cvt_cl_ctx *c = cvt_alloc(o->alloc, sizeof *c);
    if (!c) return CVT_ERR_NOMEM;
    memset(c, 0, sizeof *c);
    c->alloc = o->alloc;
    c->order_by_count = o->order_by_count;
    cvt_status s = init(c, o);
    if (s != CVT_OK) {
        if (why && why_len)
            snprintf(why, why_len, "%s",
                     c->err[0] ? c->err : cvt_status_str(s));
        cvt_cl_delete(c);
        return s;
    }
    *out = c;
    return CVT_OK;
}

/* PoCL 3.1's worker threads still do some bookkeeping on a command's event
 * after clFinish has returned.  Deleting a context and creating another
 * right away (a 1-unit sub-device, then the whole device, as the benchmarks
 * do) crashed in POclReleaseEvent on a worker thread in about half of the
 * runs.  No OpenCL call waits for that bookkeeping (the event's reference
 * count does not show it), so the context waits 2 ms after clFinish: no
 * crash in 40 runs (1 ms: none in 8).  A mitigation of a driver race, not
 * a proof; contexts live for a whole run, so the cost does not show. */
static void settle(void)
{
    struct timespec ts = {0, 2000000};
    nanosleep(&ts, NULL);
}

void cvt_cl_delete(cvt_cl_ctx *c)
{
    if (!c) return;
    if (c->queue) {
        clFinish(c->queue);
        settle();
    }
    for (int i = 0; i < N_BUF; i++)
        if (c->buf[i].m) clReleaseMemObject(c->buf[i].m);
    if (c->bad) clReleaseMemObject(c->bad);
    release_program(c);
    if (c->queue) clReleaseCommandQueue(c->queue);
    if (c->context) clReleaseContext(c->context);
    if (c->sub) clReleaseDevice(c->sub);
    cvt_free(c->alloc, c->rho_src);
    cvt_free(c->alloc, c->rho_text);
    cvt_free(c->alloc, c);
}

const char *cvt_cl_error(const cvt_cl_ctx *c) { return c->err; }
cvt_cl_timing cvt_cl_last_timing(const cvt_cl_ctx *c) { return c->timing; }
const char *cvt_cl_device_name(const cvt_cl_ctx *c) { return c->name; }
int cvt_cl_units(const cvt_cl_ctx *c) { return c->units; }
int cvt_cl_density_vectorised(const cvt_cl_ctx *c) { return !c->rho_scalar; }

/* --- integration ---------------------------------------------------------- */

/* Wraps host memory [p, p + bytes) (at least `need` bytes used) as a
 * zero-copy buffer, reusing the previous wrapper when it still covers it. */
static cvt_status wrap(cvt_cl_ctx *c, int which, const void *p, size_t need,
                       size_t bytes, cl_mem_flags flags)
{
    hbuf *h = &c->buf[which];
    if (bytes < need) bytes = need;
    if (h->m && h->p == p && need <= h->bytes) return CVT_OK;
    if (h->m) clReleaseMemObject(h->m);
    h->m = NULL;
    h->p = NULL;
    CL_MAKE(c, h->m, clCreateBuffer, c->context, flags | CL_MEM_USE_HOST_PTR,
            bytes, (void *)p);
    h->p = p;
    h->bytes = bytes;
    return CVT_OK;
}

/* Enqueues a map and an unmap of [0, bytes): on a zero-copy device this
 * costs nothing, on another it moves the data, and either way it is what
 * the OpenCL memory model asks for around host access to a USE_HOST_PTR
 * buffer.  Not blocking: the in-order queue runs it before what follows,
 * and the caller waits once for the lot (every blocking call is a round
 * trip to PoCL's worker threads). */
static cvt_status sync_buf(cvt_cl_ctx *c, int which, size_t bytes,
                           cl_map_flags flags)
{
    void *p;
    CL_MAKE(c, p, clEnqueueMapBuffer, c->queue, c->buf[which].m, CL_FALSE,
            flags, 0, bytes, 0, NULL, NULL);
    CL_CALL(c, clEnqueueUnmapMemObject, c->queue, c->buf[which].m, p, 0, NULL,
            NULL);
    return CVT_OK;
}

cvt_status cvt_cl_integrate(cvt_cl_ctx *c, const cvt_cells *cells,
                            const double *gen_xy, int degree, int want_linf,
                            cvt_moments *out)
{
    c->err[0] = 0;
    memset(&c->timing, 0, sizeof c->timing);
    if (!cells || !out || (cells->n && (!gen_xy || !cells->start)))
        return fail(c, CVT_ERR_INPUT, "missing cells, generators or output");
    size_t n = cells->n;
    if (n >= CVT_CL_NO_CELL)
        return fail(c, CVT_ERR_INPUT, "too many cells for the OpenCL path");
    if (degree <= 0) degree = c->degree;
    /* a constant density: the serial path integrates in closed form, exact
     * at any degree; degree 2 makes the kernel exact too (e2 is quadratic) */
    if (c->uniform && degree < 2) degree = 2;
    int w = want_linf ? c->w_linf : c->w_l2;
    if (degree != c->degree || w != c->w) {
        c->w = w;
        CVT_TRY(build(c, degree));
    }
    CVT_TRY(cvt_moments_reserve(out, n));
    out->n = n;
    if (want_linf && n && !out->einf)
        return fail(c, CVT_ERR_INTERNAL, "cvt_moments has no einf array");
    if (n == 0) return CVT_OK;
    size_t nv = cells->start[n];
    if (nv == 0) { /* every cell empty */
        for (size_t i = 0; i < n; i++) {
            out->mass[i] = out->mx[i] = out->my[i] = out->e2[i] = 0;
            if (want_linf) out->einf[i] = 0;
        }
        return CVT_OK;
    }

    double t0 = cvt_now();
    const cl_mem_flags RO = CL_MEM_READ_ONLY, WO = CL_MEM_WRITE_ONLY;
    size_t vcap = cells->cap_v >= nv ? cells->cap_v : nv;
    size_t ocap = out->cap >= n ? out->cap : n;
    CVT_TRY(wrap(c, B_START, cells->start, (n + 1) * sizeof(cvt_idx), 0, RO));
    CVT_TRY(wrap(c, B_VX, cells->vx, nv * sizeof(double),
                 vcap * sizeof(double), RO));
    CVT_TRY(wrap(c, B_VY, cells->vy, nv * sizeof(double),
                 vcap * sizeof(double), RO));
    CVT_TRY(wrap(c, B_GEN, gen_xy, 2 * n * sizeof(double), 0, RO));
    double *const outs[5] = {out->mass, out->mx, out->my, out->e2,
                             want_linf ? out->einf : &c->dummy};
    for (int i = 0; i < 5; i++)
        CVT_TRY(wrap(c, B_MASS + i, outs[i],
                     (i < 4 || want_linf ? n : 1) * sizeof(double),
                     (i < 4 || want_linf ? ocap : 1) * sizeof(double), WO));
    /* The host wrote the inputs since the last call. */
    size_t in_bytes[4] = {(n + 1) * sizeof(cvt_idx), nv * sizeof(double),
                          nv * sizeof(double), 2 * n * sizeof(double)};
    for (int i = 0; i < 4; i++)
        CVT_TRY(sync_buf(c, B_START + i, in_bytes[i], CL_MAP_WRITE));
    c->bad_init = CVT_CL_NO_CELL;
    CL_CALL(c, clEnqueueWriteBuffer, c->queue, c->bad, CL_FALSE, 0,
            sizeof c->bad_init, &c->bad_init, 0, NULL, NULL);

    for (int i = 0; i < 9; i++)
        CL_CALL(c, clSetKernelArg, c->kernel, (cl_uint)(CVT_CL_ARG_START + i),
                sizeof(cl_mem), &c->buf[B_START + i].m);
    cl_uint nc = (cl_uint)n;
    cl_int linf = want_linf ? 1 : 0, sort = c->order_by_count ? 1 : 0;
    CL_CALL(c, clSetKernelArg, c->kernel, CVT_CL_ARG_BAD, sizeof(cl_mem),
            &c->bad);
    CL_CALL(c, clSetKernelArg, c->kernel, CVT_CL_ARG_NCELLS, sizeof nc, &nc);
    CL_CALL(c, clSetKernelArg, c->kernel, CVT_CL_ARG_LINF, sizeof linf, &linf);
    CL_CALL(c, clSetKernelArg, c->kernel, CVT_CL_ARG_SORT, sizeof sort, &sort);
    double t1 = cvt_now();

    size_t items = (n + CVT_CL_GROUP - 1) / CVT_CL_GROUP;
    size_t local = CVT_CL_LOCAL;
    size_t global = (items + local - 1) / local * local;
    CL_CALL(c, clEnqueueNDRangeKernel, c->queue, c->kernel, 1, NULL, &global,
            &local, 0, NULL, NULL);
    CL_CALL(c, clFinish, c->queue);
    double t2 = cvt_now();

    for (int i = 0; i < (want_linf ? 5 : 4); i++)
        CVT_TRY(sync_buf(c, B_MASS + i, n * sizeof(double), CL_MAP_READ));
    c->bad_value = CVT_CL_NO_CELL;
    CL_CALL(c, clEnqueueReadBuffer, c->queue, c->bad, CL_TRUE, 0,
            sizeof c->bad_value, &c->bad_value, 0, NULL, NULL);
    cl_uint bad = c->bad_value;
    double t3 = cvt_now();
    c->timing.upload = t1 - t0;
    c->timing.kernel = t2 - t1;
    c->timing.readback = t3 - t2;
    if (bad != CVT_CL_NO_CELL)
        return fail(c, CVT_ERR_INPUT,
                    "density negative or not finite in cell %u (generator "
                    "%.17g, %.17g)", (unsigned)bad, gen_xy[2 * (size_t)bad],
                    gen_xy[2 * (size_t)bad + 1]);
    return CVT_OK;
}

/* --- listing -------------------------------------------------------------- */

size_t cvt_cl_info(char *buf, size_t cap, cvt_status *status)
{
    cvt_cl_ctx c;
    memset(&c, 0, sizeof c);
    size_t k = 0;
#define OUT(...)                                                              \
    do {                                                                      \
        int w_ = snprintf(buf ? buf + (k < cap ? k : cap) : NULL,             \
                          k < cap ? cap - k : 0, __VA_ARGS__);                \
        if (w_ > 0) k += (size_t)w_;                                          \
    } while (0)
    if (buf && cap) buf[0] = 0;
    char why[256];
    if (cvt_cl_env_prepare(0, why, sizeof why) != CVT_OK) OUT("note: %s\n", why);
    cl_platform_id plat[MAX_PLAT];
    cl_uint np = 0;
    if (get_platforms(&c, plat, &np) != CVT_OK) {
        OUT("%s\n", c.err);
        if (status) *status = CVT_ERR_CL;
        return k;
    }
    int seen = 0;
    for (cl_uint p = 0; p < np; p++) {
        char pn[128], pv[128];
        plat_name(plat[p], pn, sizeof pn);
        pv[0] = 0;
        clGetPlatformInfo(plat[p], CL_PLATFORM_VERSION, sizeof pv, pv, NULL);
        pv[sizeof pv - 1] = 0;
        OUT("platform %u: %s (%s)\n", (unsigned)p, pn, pv);
        cl_device_id dev[MAX_DEV];
        cl_uint nd = get_devices(plat[p], dev);
        if (nd == 0) OUT("  no device (clGetDeviceIDs: CL_DEVICE_NOT_FOUND)\n");
        for (cl_uint d = 0; d < nd; d++, seen++) {
            char dn[160], cv[64];
            cl_uint cu = 0;
            cl_device_type ty = 0;
            cl_device_partition_property sup[8] = {0};
            size_t got = 0;
            dev_str(dev[d], CL_DEVICE_NAME, dn, sizeof dn);
            dev_str(dev[d], CL_DEVICE_OPENCL_C_VERSION, cv, sizeof cv);
            clGetDeviceInfo(dev[d], CL_DEVICE_MAX_COMPUTE_UNITS, sizeof cu, &cu,
                            NULL);
            clGetDeviceInfo(dev[d], CL_DEVICE_TYPE, sizeof ty, &ty, NULL);
            if (clGetDeviceInfo(dev[d], CL_DEVICE_PARTITION_PROPERTIES,
                                sizeof sup, sup, &got) != CL_SUCCESS)
                got = 0;
            int fission = got >= sizeof sup[0] && sup[0] != 0;
            OUT("  device %d: %s; %s; %u compute units; fission %s; fp64 %s; "
                "%s\n", seen, dn,
                ty & CL_DEVICE_TYPE_CPU ? "CPU"
                : ty & CL_DEVICE_TYPE_GPU ? "GPU" : "other",
                (unsigned)cu, fission ? "yes" : "no",
                has_fp64(dev[d]) ? "yes" : "no", cv);
        }
    }
    if (status) *status = seen ? CVT_OK : CVT_ERR_CL;
    if (!seen) OUT("no OpenCL device found\n");
#undef OUT
    return k;
}
