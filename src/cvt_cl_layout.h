/* cvt_cl_layout: the buffer layout shared by the OpenCL host code
 * (cvt_integrate_cl.c) and the centroid kernel (kernels/cvt_moments.cl).
 * Plain C99 with integer constants only, so that both compilers read it.
 *
 * The kernel does not #include this file (PoCL resolves relative includes
 * against its cache directory, not ours); the host passes every constant
 * below to the kernel build as -DNAME=value, so this header stays the one
 * place where the numbers live.
 *
 * Layout (see cvt_integrate_cl.h for the reasons):
 * - one work-item takes CVT_CL_GROUP consecutive cells, orders them by
 *   vertex count and integrates them in blocks of CVT_CL_W cells, lane j
 *   of a double vector holding the block's j-th cell;
 * - cells are read straight from the CSR arrays of cvt_cells (start, vx, vy)
 *   and the interleaved generators; lanes of one block step through their
 *   fan triangles together, a cell with fewer vertices than the block's
 *   largest one integrating the empty triangle (0, 0, 0) on its extra steps;
 * - results go to plain per-cell arrays (mass, mx, my, e2, einf), each lane
 *   writing its own cell.
 */
#ifndef CVT_CL_LAYOUT_H
#define CVT_CL_LAYOUT_H

/* Cells a block, CVT_CL_W in the kernel: the width of its double vectors,
 * 2, 4 or 8, chosen by the host from the device's native double vector
 * width and the kind of call (see cvt_integrate_cl.c; -DCVT_CL_W=2, 4 or 8
 * on the host build forces it, for measurements). */

/* Cells per work-item, ordered by vertex count inside the kernel: 64 cells
 * leave about 2.5% of the steps to padding (Poisson-Voronoi vertex counts;
 * 256 cells: 0.7%, 32: 4.5%), and the sort costs well under 1% of the
 * integration.  A multiple of 8. */
#ifndef CVT_CL_GROUP
#define CVT_CL_GROUP 64
#endif
/* Vertex counts the kernel's sort tells apart (larger ones share a key). */
#define CVT_CL_KEYS 64

/* Work-items per work-group.  PoCL runs one work-group per worker thread at
 * a time and hands work-groups to threads in chunks (of up to 64 at the
 * end of a launch): 2 work-items (128 cells) a group keep a chunk short
 * enough to balance the threads and amortise the dispatch cost (see
 * bench/bench_centroids.c). */
#ifndef CVT_CL_LOCAL
#define CVT_CL_LOCAL 2
#endif

/* Lane value of a padding lane (no cell). */
#define CVT_CL_NO_CELL 0xffffffffu

/* Kernel argument indices of cvt_moments. */
#define CVT_CL_ARG_START 0    /* uint   start[n + 1]                    */
#define CVT_CL_ARG_VX 1       /* double vx[start[n]]                    */
#define CVT_CL_ARG_VY 2       /* double vy[start[n]]                    */
#define CVT_CL_ARG_GEN 3      /* double gen_xy[2 n]                     */
#define CVT_CL_ARG_MASS 4     /* double mass[n]                         */
#define CVT_CL_ARG_MX 5       /* double mx[n]                           */
#define CVT_CL_ARG_MY 6       /* double my[n]                           */
#define CVT_CL_ARG_E2 7       /* double e2[n]                           */
#define CVT_CL_ARG_EINF 8     /* double einf[n] (1 element when unused) */
#define CVT_CL_ARG_BAD 9      /* uint   bad[1]: smallest cell whose     */
                              /*        density was < 0 or not finite   */
#define CVT_CL_ARG_NCELLS 10  /* uint   number of cells                 */
#define CVT_CL_ARG_LINF 11    /* int    nonzero: fill einf              */
#define CVT_CL_ARG_SORT 12    /* int    nonzero: order by vertex count  */
#define CVT_CL_N_ARGS 13

#endif
