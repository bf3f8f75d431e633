/* cvt_lloyd: the iteration driver.  Each iteration rebuilds the
 * triangulation of the current generators (serial C), builds their Voronoi
 * cells clipped to the domain, integrates mass, first moments and energy per
 * cell (serial C or the OpenCL kernel), and moves every generator to its
 * cell's centroid.  No I/O; progress goes to an optional callback.
 *
 * Allocation happens in cvt_lloyd_new and in the first iteration, which
 * sizes every buffer; later iterations allocate nothing (tested with a
 * counting allocator).  Results depend only on the inputs and the seed,
 * never on the number of compute units.
 *
 * Ownership: cvt_lloyd_new copies the generators; the domain and the
 * density are borrowed and must outlive the context.  Pointers returned by
 * the accessors stay valid until the next step or cvt_lloyd_delete.
 */
#ifndef CVT_LLOYD_H
#define CVT_LLOYD_H

#include "cvt_base.h"
#include "cvt_cells.h"
#include "cvt_density.h"
#include "cvt_domain.h"
#include "cvt_dt.h"
#include "cvt_integrate.h"

typedef enum cvt_centroid_path {
    CVT_CENTROIDS_SERIAL = 0,
    CVT_CENTROIDS_OPENCL = 1, /* an error when no device can be used */
    CVT_CENTROIDS_AUTO = 2    /* OpenCL when a device works, else serial */
} cvt_centroid_path;

/* What one iteration measured; energies are those of the generators the
 * iteration started from. */
typedef struct cvt_iter_info {
    int iter;             /* 1-based */
    double energy;        /* sum of int rho |y - x_i|_2^2 */
    double energy_inf;    /* sum of int rho |y - x_i|_inf^2: L-inf runs with
                             params.energy_inf set, NaN otherwise */
    double max_move;      /* largest move / sqrt(area of its cell) */
    double t_triangulate, t_cells, t_centroids, t_move; /* seconds */
    /* the same phases in CPU seconds of the calling thread (the OpenCL
     * path's centroids run on other threads and are not in c_centroids,
     * nor are the cells' other threads in c_cells) */
    double c_triangulate, c_cells, c_centroids, c_move;
    int repaired;         /* the triangulation was repaired by flips */
} cvt_iter_info;

typedef struct cvt_params {
    cvt_norm norm;              /* CVT_NORM_L2 */
    int iters;                  /* iteration limit, >= 1 (100) */
    double tol;                 /* stop when max_move < tol (0: never) */
    int degree;                 /* quadrature degree (5) */
    cvt_centroid_path centroids;/* CVT_CENTROIDS_SERIAL */
    const char *cl_device;      /* NULL: CVT_CL_DEVICE or the first */
    int threads;                /* OpenCL compute units, 0 = all */
    /* threads building the cells (cvt_cells_set_threads): 1, the calling
     * thread (the default); k > 1, a pool of k; 0, one a processor.  The
     * result is the same for every count */
    int cell_threads;
    /* L-inf runs: also integrate the L-inf energy in every iteration
     * (cvt_iter_info.energy_inf).  Off by default: Lloyd does not need it,
     * and its diagonal splits of the fan triangles cost about as much again
     * as the centroids themselves (serial path); cvt_lloyd_energy gives it
     * for the final generators. */
    int energy_inf;
    cvt_log_fn log;             /* one-line notes (fallbacks), may be NULL */
    void *log_ctx;
    /* called after every iteration; a nonzero return stops the run */
    int (*progress)(void *ctx, const cvt_iter_info *info);
    void *progress_ctx;
    const cvt_allocator *alloc;
} cvt_params;

cvt_params cvt_params_default(void);

typedef struct cvt_lloyd cvt_lloyd;

/* Sets up a run on n generators xy (copied) in dom under rho.  Checks the
 * input: n >= 3, iters >= 1, finite generators inside the domain (the first
 * one outside is named in why), a known quadrature degree.  With OpenCL
 * centroids it opens the device and builds the kernel (auto falls back to
 * serial with a note through params.log).  Errors: CVT_ERR_INPUT,
 * CVT_ERR_CL, CVT_ERR_NOMEM, with a one-line cause in why. */
cvt_status cvt_lloyd_new(const cvt_params *p, const cvt_domain *dom,
                         const cvt_density *rho, const double *xy, size_t n,
                         cvt_lloyd **out, char *why, size_t why_len);
void cvt_lloyd_delete(cvt_lloyd *L);

/* One iteration. */
cvt_status cvt_lloyd_step(cvt_lloyd *L, cvt_iter_info *info);

/* Iterates until params.iters iterations, max_move < tol, or the progress
 * callback asks to stop; then triangulates and builds the cells of the final
 * generators.  *done receives the number of iterations made. */
cvt_status cvt_lloyd_run(cvt_lloyd *L, int *done);

/* Builds the triangulation and cells of the current generators (what
 * cvt_lloyd_run does at the end), e.g. to draw the initial state. */
cvt_status cvt_lloyd_finish(cvt_lloyd *L);

/* Energies of the current generators (after cvt_lloyd_run; otherwise it
 * builds their triangulation and cells first, as cvt_lloyd_finish does):
 * *e2 = sum of int rho |y - x_i|_2^2 and, in L-inf runs, *einf = sum of
 * int rho |y - x_i|_inf^2 (NaN in L2 runs).  Either pointer may be NULL.
 * The moments accessor then shows these. */
cvt_status cvt_lloyd_energy(cvt_lloyd *L, double *e2, double *einf);

/* Accessors: the generators (2n doubles), the triangulation and the cells of
 * the last step or finish, the moments of the last step, and which centroid
 * path is in use ("serial" or the OpenCL device's description).
 * The context numbers the generators along a Hilbert curve (for memory
 * locality); all of these use that numbering, and input_index[k] is the
 * index in the caller's array of generator k. */
const double *cvt_lloyd_points(const cvt_lloyd *L, size_t *n);
const cvt_idx *cvt_lloyd_input_index(const cvt_lloyd *L);
const cvt_dt *cvt_lloyd_dt(const cvt_lloyd *L);
const cvt_cells *cvt_lloyd_cells(const cvt_lloyd *L);
const cvt_moments *cvt_lloyd_moments(const cvt_lloyd *L);
const char *cvt_lloyd_backend(const cvt_lloyd *L);
/* Error text of the last failed step ("" if none). */
const char *cvt_lloyd_error(const cvt_lloyd *L);

/* Initial generators: n random points of dom with point density
 * proportional to rho^(1/2), the asymptotic point density of a CVT in 2D
 * (rejection sampling against the largest sampled value, times a safety
 * factor), from the seed.  *xy is allocated with a and belongs to the caller. */
cvt_status cvt_lloyd_sample(const cvt_domain *dom, const cvt_density *rho,
                            size_t n, uint64_t seed, const cvt_allocator *a,
                            double **xy);

/* The number of generators a size field asks for: the integral of 1/h^2
 * over the domain (a midpoint rule on a fine grid), rounded, at least 3. */
size_t cvt_lloyd_count_from_size(const cvt_domain *dom, const cvt_density *rho);

#endif
