/* SPDX-License-Identifier: Apache-2.0 */
/* pnt_cl_trace_params.h — the scalar arguments of the transmittance kernel
 * (pnt_cl_tracker.cl), one by-value struct instead of 11 kernel arguments.
 * Read by the host (cl_tracker.c, C11) and, embedded in front of
 * pnt_cl_tracker.cl, by the OpenCL C 1.2 compiler: one declaration, so the
 * member order cannot drift. The layout is the same on both sides because
 * every member is a 4-byte int, uint or float (no vector types, whose
 * alignment differs, no pointers, which struct arguments may not hold):
 * no padding, size PNT_CL_TRACE_PARAMS_WORDS * 4, checked on both sides. */
#ifndef PNT_CL_TRACE_PARAMS_H
#define PNT_CL_TRACE_PARAMS_H

#ifdef __OPENCL_VERSION__
typedef int pnt_cl_i32;
typedef uint pnt_cl_u32;
#else
#include <stdint.h>
typedef int32_t pnt_cl_i32;
typedef uint32_t pnt_cl_u32;
#endif

typedef struct pnt_cl_trace_params {
  float box_min[3], box_max[3]; /* the grid's box                           */
  pnt_cl_i32 res[3];            /* the grid's resolution                    */
  pnt_cl_u32 n;                 /* rays in the launch                       */
  pnt_cl_u32 cell_count;        /* res[0] * res[1] * res[2]                 */
  pnt_cl_i32 estimator;         /* PNT_K_EST_* (pnt_kernel.h)               */
  pnt_cl_i32 mode;              /* PNT_K_MODE_*                             */
  pnt_cl_i32 walk_on;           /* 1: keep walking at weight 0              */
  float adaptive_floor;         /* the adaptive ratio tracker's floor       */
  float initial_majorant;       /* cells still at it count as "initial"     */
  float max_work;               /* PNT_TRACKER_MAX_EXPECTED_STEPS, in float */
} pnt_cl_trace_params;

#define PNT_CL_TRACE_PARAMS_WORDS 17

/* A negative array size if the layout is not 17 packed 4-byte words
 * (OpenCL C 1.2 has no _Static_assert; this works in both languages). */
typedef char pnt_cl_trace_params_size_check
    [sizeof(pnt_cl_trace_params) == PNT_CL_TRACE_PARAMS_WORDS * 4 ? 1 : -1];

#endif /* PNT_CL_TRACE_PARAMS_H */
