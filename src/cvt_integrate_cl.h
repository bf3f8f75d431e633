/* cvt_integrate_cl: the OpenCL centroid backend (host side; the kernel is
 * kernels/cvt_moments.cl).  It fills the same cvt_moments as
 * cvt_integrate_serial, from the same cells, with the same fan triangles and
 * quadrature rule, in double precision (cl_khr_fp64 required).  Tested to
 * agree with the serial path to 1e-12 relative per cell (tests/
 * test_integrate_cl.c); results do not depend on the number of compute units
 * (each cell is summed by one work-item in a fixed order).
 *
 * Layout (chosen by bench/bench_centroids.c, figures in bench/RESULTS.md):
 * blocks of cells, one lane of an explicit double vector per cell (the
 * vector width is the device's native double width, 4 on AVX2 and 8 on
 * AVX-512; with the L-inf energy on AVX2, 2), reading the CSR cells and
 * generators in place (zero-copy CL_MEM_USE_HOST_PTR buffers on a CPU
 * device).  A work-item sorts its 64
 * consecutive cells by vertex count, so lanes of a block mostly have the
 * same number of fan triangles while a block's reads stay close together;
 * the host prepares nothing but the buffers (the same sort on the host, in
 * windows of 256 cells, took 7-9 ms at 1e6 cells, serial, against a kernel
 * of 80 ms on 2 units).  Results are written to the caller's cvt_moments
 * arrays in place.  All commands of one call are enqueued without blocking
 * and waited for twice (kernel, results), since each wait is a round trip
 * to PoCL's worker threads.
 *
 * Environment: before its first OpenCL call the context sets POCL_CACHE_DIR
 * (without overwriting a user's value) to a writable directory, because PoCL
 * reports "no device" when its kernel cache is not writable, and
 * POCL_AFFINITY=1 when the process may use every CPU (see
 * cvt_cl_env_prepare).  setenv is not
 * thread-safe: create contexts before starting threads that read the
 * environment.  CVT_CL_DEVICE selects a device when the options do not.
 *
 * Ownership: cvt_cl_new allocates the context, cvt_cl_delete frees it; the
 * context keeps OpenCL wrappers around the caller's arrays between calls (no
 * allocation once sizes have settled) and never keeps a pointer it does not
 * own beyond the next cvt_cl_integrate or cvt_cl_delete.  One context is used
 * by one thread at a time.
 */
#ifndef CVT_INTEGRATE_CL_H
#define CVT_INTEGRATE_CL_H

#include "cvt_base.h"
#include "cvt_cells.h"
#include "cvt_density.h"
#include "cvt_integrate.h"

typedef struct cvt_cl_ctx cvt_cl_ctx; /* defined in cvt_integrate_cl.c */

typedef struct cvt_cl_options {
    /* NULL: the environment variable CVT_CL_DEVICE, else the first device
     * with double precision.  All digits: the device's index in the list of
     * cvt_cl_info.  Otherwise a case-insensitive substring of
     * "<platform name> / <device name>". */
    const char *device;
    /* Compute units to use, 0 = all.  Fewer than the device has uses device
     * fission (a sub-device); see cvt_cl_env_prepare for devices without. */
    int n_units;
    /* The density compiled into the kernel, and the quadrature degree to
     * build for first (cvt_cl_integrate rebuilds on another degree). */
    const cvt_density *rho;
    int degree;
    /* Optional OpenCL C source defining `static real_t cvt_rho(real_t x,
     * real_t y)`, used instead of cvt_density_cl_source(rho) (custom
     * densities, tests).  rho may then be NULL. */
    const char *rho_source;
    /* 1 (default): cells sorted by vertex count within each work-item's
     * 64; 0: blocks of consecutive cells, padded to the largest (for
     * benchmarks).  Either way the results are the same bits. */
    int order_by_count;
    const cvt_allocator *alloc;
} cvt_cl_options;

/* All devices, all compute units, degree 5; rho must still be set. */
cvt_cl_options cvt_cl_options_default(void);

/* Sets POCL_CACHE_DIR to a writable directory ($XDG_CACHE_HOME/cvt-pocl,
 * $HOME/.cache/cvt-pocl, $TMPDIR or /tmp: cvt-pocl-<uid>) unless already set,
 * and, when n_units > 0, POCL_MAX_PTHREAD_COUNT=n_units unless set (the way
 * to fewer threads on a device without fission; it binds the whole process,
 * so call it before any OpenCL call and only from a program's main).
 * Also sets POCL_AFFINITY=1 (PoCL's worker i on CPU i) unless set, when the
 * process may run on every CPU and POCL_MAX_PTHREAD_COUNT (if set) asks for
 * no more workers than CPUs: unpinned, the workers woken for a launch were
 * often stacked on one CPU for several milliseconds.
 * Returns CVT_ERR_IO with the reason in why when no directory is writable.
 * cvt_cl_new calls it with n_units = 0. */
cvt_status cvt_cl_env_prepare(int n_units, char *why, size_t why_len);

/* Opens the device, creates the queue and builds the kernel.  On failure
 * returns CVT_ERR_CL (no platform, no device, no fp64, a cl* call that
 * failed: its name and error code; a failed build: the log and the density
 * expression), CVT_ERR_INPUT (bad options) or CVT_ERR_NOMEM, with a
 * one-line cause (plus the build log) in why, and *out = NULL. */
cvt_status cvt_cl_new(const cvt_cl_options *opt, cvt_cl_ctx **out, char *why,
                      size_t why_len);
void cvt_cl_delete(cvt_cl_ctx *ctx);

/* Integrates every cell of `cells` about its generator gen_xy[2i..2i+1]
 * into out (grown to cells->n; einf only with want_linf), exactly as
 * cvt_integrate_serial does.  degree <= 0 means the context's degree.
 * Errors: CVT_ERR_INPUT for an unknown degree or a density value that is
 * negative or not finite (cvt_cl_error names the cell), CVT_ERR_CL,
 * CVT_ERR_NOMEM. */
cvt_status cvt_cl_integrate(cvt_cl_ctx *ctx, const cvt_cells *cells,
                            const double *gen_xy, int degree, int want_linf,
                            cvt_moments *out);

/* Text of the last error of ctx ("" after success); valid until the next
 * call on ctx. */
const char *cvt_cl_error(const cvt_cl_ctx *ctx);

/* Seconds spent in the phases of the last cvt_cl_integrate: host
 * preparation (buffer wrapping, enqueueing the input maps: the "upload" of
 * a zero-copy device), the kernel (enqueue to finish, the input maps
 * included) and making the results visible to the host (map/unmap: the
 * "readback"). */
typedef struct cvt_cl_timing {
    double upload, kernel, readback;
} cvt_cl_timing;
cvt_cl_timing cvt_cl_last_timing(const cvt_cl_ctx *ctx);

/* "<platform> / <device>, N compute units" of the device in use. */
const char *cvt_cl_device_name(const cvt_cl_ctx *ctx);
/* Compute units in use (of the sub-device when fission was used). */
int cvt_cl_units(const cvt_cl_ctx *ctx);
/* 1 when the density runs over vectors of cells, 0 when its source needed
 * the scalar fallback (one call a lane, slower). */
int cvt_cl_density_vectorised(const cvt_cl_ctx *ctx);

/* Lists every platform and device (index as accepted by options.device,
 * type, compute units, fission, fp64, OpenCL C version), one line each,
 * into buf (snprintf style: returns the length needed, excluding the NUL).
 * When no platform or device exists, the text says why and *status (if not
 * NULL) receives CVT_ERR_CL; otherwise CVT_OK. */
size_t cvt_cl_info(char *buf, size_t cap, cvt_status *status);

#endif
