/* SPDX-License-Identifier: Apache-2.0 */
/* Private to the OpenCL adapter: handle layouts, program cache, errors. */
#ifndef PNT_CL_INTERNAL_H
#define PNT_CL_INTERNAL_H

#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/cl.h>

#include "pnt/pnt_opencl.h"

/* The programs a context may build; each is built at most once. */
typedef enum pnt_cl_program_id {
  PNT_CL_PROGRAM_RECORD = 0,  /* clamp + record only (fast to build)      */
  PNT_CL_PROGRAM_TRACKER_FIRST = 1, /* + pnt_medium_kind: one per medium  */
  PNT_CL_PROGRAM_TRACKER_NANOVDB = PNT_CL_PROGRAM_TRACKER_FIRST + 6,
  PNT_CL_PROGRAM_COUNT = PNT_CL_PROGRAM_TRACKER_NANOVDB + 1
} pnt_cl_program_id;

/* A tracker program built around a renderer's density source, cached by
 * (source, options). */
typedef struct pnt_cl_user_program {
  char *source;  /* owned copy */
  char *options; /* owned copy, "" if none */
  cl_program program;
} pnt_cl_user_program;

struct pnt_cl_context {
  cl_platform_id platform;
  cl_device_id device;
  cl_context context;
  cl_command_queue queue;
  int is_gpu;
  size_t max_work_group_size;
  char device_name[256];
  char platform_name[256];
  char *build_options;  /* the desc's extra options, owned, may be NULL */
  char *build_log;      /* last failed build's log, owned, may be NULL  */
  unsigned build_count;
  cl_program programs[PNT_CL_PROGRAM_COUNT];
  pnt_cl_user_program *user_programs; /* owned, user_count entries */
  size_t user_count;
};

struct pnt_cl_recorder {
  pnt_cl_context *ctx;
  const pnt_grid *grid;
  uint32_t cell_count;
  cl_mem majorants;     /* cell_count floats                            */
  cl_mem max_bits;      /* cell_count uints: float bits, 0 = none       */
  cl_mem group_counts;  /* 3 uints per work-group of the last launch    */
  size_t group_capacity;
  int in_pass;
  pnt_recorder_counts counts;
};

/* Embedded kernel sources (generated from kernels/ at build time). */
extern const char pnt_cl_source_kernel_header[]; /* include/pnt/pnt_kernel.h */
extern const char pnt_cl_source_record[];
extern const char pnt_cl_source_rng[];
extern const char pnt_cl_source_media[];
extern const char pnt_cl_source_tracker[];
extern const char pnt_cl_source_pnanovdb[]; /* "" if NanoVDB was not found */

/* Sets the thread's message (printf-style) and returns status. */
pnt_status pnt_cl_fail(pnt_status status, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* A readable name for an OpenCL error code. */
const char *pnt_cl_error_string(cl_int err);

/* The cached program `id`, built on first use. */
pnt_status pnt_cl_get_program(pnt_cl_context *ctx, pnt_cl_program_id id,
                              cl_program *out);

/* The tracker program around a renderer's density source (record + rng +
 * source + tracker), built on first use per (source, options) and cached
 * in the context. Errors: OUT_OF_MEMORY, CORRUPT_DATA (build log kept). */
pnt_status pnt_cl_get_user_program(pnt_cl_context *ctx, const char *source,
                                   const char *options, cl_program *out);

/* Makes sure rec->group_counts holds n_groups * 3 uints. */
pnt_status pnt_cl_recorder_reserve_groups(pnt_cl_recorder *rec,
                                          size_t n_groups);

/* Reads the group counts of the last launch and adds them to rec->counts. */
pnt_status pnt_cl_recorder_collect_counts(pnt_cl_recorder *rec,
                                          size_t n_groups);

/* Local size used for tracker and clamp launches on this device. */
size_t pnt_cl_local_size(const pnt_cl_context *ctx);

#endif /* PNT_CL_INTERNAL_H */
