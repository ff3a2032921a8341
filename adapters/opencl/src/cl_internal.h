/* SPDX-License-Identifier: Apache-2.0 */
/* Private to the OpenCL adapter: handle layouts, program cache, errors. */
#ifndef PNT_CL_INTERNAL_H
#define PNT_CL_INTERNAL_H

#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/cl.h>

#include "pnt/pnt_opencl.h"
#include "pnt_fail.h" /* errors: pnt_fail, the core's one channel */

/* The programs a context may build; each is built at most once. */
typedef enum pnt_cl_program_id {
  PNT_CL_PROGRAM_RECORD = 0,  /* clamp + record only (fast to build)      */
  PNT_CL_PROGRAM_TRACKER_FIRST = 1, /* + pnt_medium_kind: one per medium  */
  PNT_CL_PROGRAM_TRACKER_NANOVDB = PNT_CL_PROGRAM_TRACKER_FIRST + 6,
  PNT_CL_PROGRAM_COUNT = PNT_CL_PROGRAM_TRACKER_NANOVDB + 1
} pnt_cl_program_id;

/* Most buffers a launch creates for itself (cl_tracker.c: 6). */
#define PNT_CL_MAX_LAUNCH_BUFFERS 8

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
  /* The host's deadline (pnt_cl_context_set_deadline) and the launch that
   * passed it and may still run: its event and the objects it uses, kept
   * until it ends (released by pnt_cl_context_ready). */
  double deadline_s;
  cl_event stuck_event;
  cl_kernel stuck_kernel;
  cl_mem stuck_mems[PNT_CL_MAX_LAUNCH_BUFFERS];
  int stuck_mem_count;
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
extern const char pnt_cl_source_user[];     /* before a renderer's density  */


/* A readable name for an OpenCL error code ("CL_OUT_OF_RESOURCES"). */
const char *pnt_cl_error_string(cl_int err);

/* The pnt_status of an OpenCL error code (cl_error.c's table): memory ->
 * OUT_OF_MEMORY, bad handles/arguments/kernels -> INVALID_ARGUMENT, sizes
 * past the device's limits -> TOO_LARGE, build failures -> CORRUPT_DATA,
 * no device/compiler -> UNSUPPORTED_VERSION, anything else -> IO. */
pnt_status pnt_cl_status(cl_int err);

/* Reports a failed OpenCL call: pnt_fail with pnt_cl_status(err) (IO for
 * CL_SUCCESS, never OK) and "<what>: <CL name> (<code>)", what printf-style. */
pnt_status pnt_cl_report(cl_int err, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* A kernel's arguments, set in order by pnt_cl_arg; the first failing
 * clSetKernelArg is kept (its index and code), so no result is ignored. */
typedef struct pnt_cl_args {
  cl_kernel kernel;
  cl_uint next;   /* index of the next argument          */
  cl_uint failed; /* index of the first failing argument */
  cl_int err;     /* its error; CL_SUCCESS: none failed  */
} pnt_cl_args;
void pnt_cl_args_begin(pnt_cl_args *args, cl_kernel kernel);
void pnt_cl_arg(pnt_cl_args *args, size_t size, const void *value);
/* PNT_OK, or pnt_cl_report of the first failure naming the kernel and the
 * argument. */
pnt_status pnt_cl_args_status(const pnt_cl_args *args, const char *kernel_name);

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

/* Waits for the launch `event` at most ctx->deadline_s seconds: PNT_OK
 * (the event, `kernel` and `mems` are the caller's to release), TOO_LARGE
 * (the deadline passed: the context keeps the event, kernel and mems until
 * the launch ends, the caller must not release them; the context is stuck)
 * or OUT_OF_MEMORY (the command failed). `what` names the work. */
pnt_status pnt_cl_wait(pnt_cl_context *ctx, cl_event event, cl_kernel kernel,
                       const cl_mem *mems, int n_mems, const char *what);

/* PNT_OK unless a launch of the context passed its deadline and still runs
 * (then TOO_LARGE with a message); once it has ended, releases what it
 * kept and returns PNT_OK. Called first by every entry point that queues
 * device work (which would block behind the stuck launch). */
pnt_status pnt_cl_context_ready(pnt_cl_context *ctx);

/* Local size used for tracker and clamp launches on this device. */
size_t pnt_cl_local_size(const pnt_cl_context *ctx);

#endif /* PNT_CL_INTERNAL_H */
