/* SPDX-License-Identifier: Apache-2.0 */
/* OpenCL context: device selection and the per-context program cache. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cl_internal.h"

void pnt_cl_context_desc_init(pnt_cl_context_desc *desc) {
  if (!desc) return;
  memset(desc, 0, sizeof *desc);
  desc->prefer_gpu = 1;
  desc->platform_contains = getenv("PNT_CL_PLATFORM");
  desc->device_contains = getenv("PNT_CL_DEVICE");
}

static int name_matches(const char *name, const char *wanted) {
  return !wanted || !*wanted || strstr(name, wanted) != NULL;
}

/* Picks the first matching device; a GPU wins over others if preferred. */
static pnt_status pick_device(const pnt_cl_context_desc *desc,
                              pnt_cl_context *ctx) {
  cl_uint n_platforms = 0;
  cl_int err = clGetPlatformIDs(0, NULL, &n_platforms);
  if (err != CL_SUCCESS || n_platforms == 0)
    return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION,
                       "no OpenCL platform (%s); install an ICD such as "
                       "pocl-opencl-icd", pnt_cl_error_string(err));
  cl_platform_id platforms[16];
  if (n_platforms > 16) n_platforms = 16;
  clGetPlatformIDs(n_platforms, platforms, NULL);
  int found = 0, found_gpu = 0;
  for (cl_uint p = 0; p < n_platforms; ++p) {
    char pname[256] = "";
    clGetPlatformInfo(platforms[p], CL_PLATFORM_NAME, sizeof pname, pname, NULL);
    if (!name_matches(pname, desc->platform_contains)) continue;
    cl_uint n_devices = 0;
    if (clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, 0, NULL, &n_devices) !=
            CL_SUCCESS || n_devices == 0)
      continue;
    cl_device_id devices[16];
    if (n_devices > 16) n_devices = 16;
    clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, n_devices, devices, NULL);
    for (cl_uint d = 0; d < n_devices; ++d) {
      char dname[256] = "";
      cl_device_type type = 0;
      clGetDeviceInfo(devices[d], CL_DEVICE_NAME, sizeof dname, dname, NULL);
      clGetDeviceInfo(devices[d], CL_DEVICE_TYPE, sizeof type, &type, NULL);
      if (!name_matches(dname, desc->device_contains)) continue;
      const int gpu = (type & CL_DEVICE_TYPE_GPU) != 0;
      if (found && !(desc->prefer_gpu && gpu && !found_gpu)) continue;
      found = 1;
      found_gpu = gpu;
      ctx->platform = platforms[p];
      ctx->device = devices[d];
      ctx->is_gpu = gpu;
      memcpy(ctx->device_name, dname, sizeof dname);
      memcpy(ctx->platform_name, pname, sizeof pname);
    }
  }
  if (!found)
    return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION,
                       "no OpenCL device matches platform '%s' device '%s'",
                       desc->platform_contains ? desc->platform_contains : "*",
                       desc->device_contains ? desc->device_contains : "*");
  return PNT_OK;
}

pnt_status pnt_cl_context_create(const pnt_cl_context_desc *desc,
                                 pnt_cl_context **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  *out = NULL;
  pnt_cl_context_desc defaults;
  if (!desc) {
    pnt_cl_context_desc_init(&defaults);
    desc = &defaults;
  }
  pnt_cl_context *ctx = (pnt_cl_context *)calloc(1, sizeof *ctx);
  if (!ctx) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate context");
  pnt_status st = pick_device(desc, ctx);
  if (st != PNT_OK) {
    free(ctx);
    return st;
  }
  cl_int err;
  ctx->context = clCreateContext(NULL, 1, &ctx->device, NULL, NULL, &err);
  if (err == CL_SUCCESS)
    ctx->queue = clCreateCommandQueue(ctx->context, ctx->device, 0, &err);
  if (err != CL_SUCCESS) {
    pnt_cl_context_destroy(ctx);
    return pnt_cl_report(err, "cannot create an OpenCL context/queue");
  }
  ctx->deadline_s = PNT_CL_DEFAULT_DEADLINE_S;
  clGetDeviceInfo(ctx->device, CL_DEVICE_MAX_WORK_GROUP_SIZE,
                  sizeof ctx->max_work_group_size, &ctx->max_work_group_size,
                  NULL);
  if (desc->build_options && *desc->build_options) {
    ctx->build_options = (char *)malloc(strlen(desc->build_options) + 1);
    if (!ctx->build_options) {
      pnt_cl_context_destroy(ctx);
      return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot copy build options");
    }
    strcpy(ctx->build_options, desc->build_options);
  }
  *out = ctx;
  return PNT_OK;
}

void pnt_cl_context_destroy(pnt_cl_context *ctx) {
  if (!ctx) return;
  /* A launch past its deadline that still runs: releasing the queue would
   * wait for it, so the OpenCL objects are left to the driver (leaked) and
   * only host memory is freed. */
  const int stuck = ctx->stuck_event && pnt_cl_context_ready(ctx) != PNT_OK;
  for (int i = 0; i < PNT_CL_PROGRAM_COUNT; ++i)
    if (ctx->programs[i] && !stuck) clReleaseProgram(ctx->programs[i]);
  for (size_t i = 0; i < ctx->user_count; ++i) {
    if (!stuck) clReleaseProgram(ctx->user_programs[i].program);
    free(ctx->user_programs[i].source);
    free(ctx->user_programs[i].options);
  }
  free(ctx->user_programs);
  if (ctx->queue && !stuck) clReleaseCommandQueue(ctx->queue);
  if (ctx->context && !stuck) clReleaseContext(ctx->context);
  free(ctx->build_options);
  free(ctx->build_log);
  free(ctx);
}

const char *pnt_cl_context_device_name(const pnt_cl_context *ctx) {
  return ctx ? ctx->device_name : "";
}
const char *pnt_cl_context_platform_name(const pnt_cl_context *ctx) {
  return ctx ? ctx->platform_name : "";
}
int pnt_cl_context_is_gpu(const pnt_cl_context *ctx) {
  return ctx ? ctx->is_gpu : 0;
}
const char *pnt_cl_context_build_log(const pnt_cl_context *ctx) {
  return ctx && ctx->build_log ? ctx->build_log : "";
}
unsigned pnt_cl_context_build_count(const pnt_cl_context *ctx) {
  return ctx ? ctx->build_count : 0;
}

size_t pnt_cl_local_size(const pnt_cl_context *ctx) {
  /* 64 fills a GPU wavefront/warp pair and lets PoCL vectorise work-items;
   * never more than the device allows. */
  size_t local = 64;
  /* PNT_CL_LOCAL_SIZE (a power of two) overrides it, for tuning. */
  const char *env = getenv("PNT_CL_LOCAL_SIZE");
  if (env && atoi(env) > 0) {
    local = 1;
    while (local * 2 <= (size_t)atoi(env)) local *= 2;
  }
  while (local > ctx->max_work_group_size) local /= 2;
  return local ? local : 1;
}

/* Builds sources with options; on a compiler error keeps the log. */
static pnt_status build_program(pnt_cl_context *ctx, const char **sources,
                                cl_uint n_sources, const char *options,
                                cl_program *out) {
  *out = NULL;
  cl_int err;
  cl_program program =
      clCreateProgramWithSource(ctx->context, n_sources, sources, NULL, &err);
  if (err != CL_SUCCESS)
    return pnt_cl_report(err, "clCreateProgramWithSource");
  /* Allocated to fit: options of any length reach the compiler whole (a
   * fixed buffer cut them, dropping a late -D without a word). */
  if (!options) options = "";
  const char *extra = ctx->build_options ? ctx->build_options : "";
  const char *std_option = "-cl-std=CL1.2";
  const size_t size = strlen(std_option) + strlen(options) + strlen(extra) + 3;
  char *all_options = (char *)malloc(size);
  if (!all_options) {
    clReleaseProgram(program);
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate %zu bytes of build options",
                       size);
  }
  snprintf(all_options, size, "%s %s %s", std_option, options, extra);
  err = clBuildProgram(program, 1, &ctx->device, all_options, NULL, NULL);
  free(all_options);
  ctx->build_count++;
  if (err != CL_SUCCESS) {
    size_t log_size = 0;
    clGetProgramBuildInfo(program, ctx->device, CL_PROGRAM_BUILD_LOG, 0, NULL,
                          &log_size);
    free(ctx->build_log);
    ctx->build_log = (char *)calloc(log_size + 1, 1);
    if (ctx->build_log && log_size)
      clGetProgramBuildInfo(program, ctx->device, CL_PROGRAM_BUILD_LOG,
                            log_size, ctx->build_log, NULL);
    clReleaseProgram(program);
    return pnt_fail(PNT_ERROR_CORRUPT_DATA,
                       "OpenCL program build failed (%s); see "
                       "pnt_cl_context_build_log(): %.200s",
                       pnt_cl_error_string(err),
                       ctx->build_log ? ctx->build_log : "");
  }
  *out = program;
  return PNT_OK;
}

pnt_status pnt_cl_context_check_source(pnt_cl_context *ctx, const char *source,
                                       const char *options) {
  if (!ctx || !source)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "context or source is NULL");
  cl_program program;
  pnt_status st = build_program(ctx, &source, 1, options, &program);
  if (st == PNT_OK) clReleaseProgram(program);
  return st;
}

pnt_status pnt_cl_get_program(pnt_cl_context *ctx, pnt_cl_program_id id,
                              cl_program *out) {
  if (ctx->programs[id]) {
    *out = ctx->programs[id];
    return PNT_OK;
  }
  const char *sources[6];
  cl_uint n = 0;
  sources[n++] = pnt_cl_source_kernel_header; /* RNG, step, constants, noise */
  const char *options = "";
  char medium_option[64];
  if (id == PNT_CL_PROGRAM_RECORD) {
    sources[n++] = pnt_cl_source_record;
  } else if (id > PNT_CL_PROGRAM_RECORD && id < PNT_CL_PROGRAM_COUNT) {
    /* One program per medium kind: the density is compiled in, no switch. */
    snprintf(medium_option, sizeof medium_option, "-DPNT_CL_MEDIUM=%d",
             (int)id - PNT_CL_PROGRAM_TRACKER_FIRST);
    options = medium_option;
    sources[n++] = pnt_cl_source_record;
    sources[n++] = pnt_cl_source_rng;
    if (id == PNT_CL_PROGRAM_TRACKER_NANOVDB) {
      if (!pnt_cl_source_pnanovdb[0])
        return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION,
                           "pnt_opencl was built without NanoVDB's PNanoVDB.h");
      sources[n++] = pnt_cl_source_pnanovdb;
    }
    sources[n++] = pnt_cl_source_media;
    sources[n++] = pnt_cl_source_tracker;
  } else {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "bad program id %d", (int)id);
  }
  pnt_status st = build_program(ctx, sources, n, options, &ctx->programs[id]);
  *out = ctx->programs[id];
  return st;
}

static char *copy_string(const char *s) {
  const size_t n = strlen(s) + 1;
  char *c = (char *)malloc(n);
  if (c) memcpy(c, s, n);
  return c;
}

pnt_status pnt_cl_get_user_program(pnt_cl_context *ctx, const char *source,
                                   const char *options, cl_program *out) {
  if (!options) options = "";
  for (size_t i = 0; i < ctx->user_count; ++i) {
    const pnt_cl_user_program *u = &ctx->user_programs[i];
    if (strcmp(u->source, source) == 0 && strcmp(u->options, options) == 0) {
      *out = u->program;
      return PNT_OK;
    }
  }
  const char *sources[6] = {pnt_cl_source_kernel_header, pnt_cl_source_record,
                            pnt_cl_source_rng, pnt_cl_source_user, source,
                            pnt_cl_source_tracker};
  cl_program program;
  pnt_status st = build_program(ctx, sources, 6, options, &program);
  if (st != PNT_OK) return st;
  pnt_cl_user_program *grown = (pnt_cl_user_program *)realloc(
      ctx->user_programs, (ctx->user_count + 1) * sizeof *grown);
  char *src_copy = copy_string(source), *opt_copy = copy_string(options);
  if (grown) ctx->user_programs = grown;
  if (!grown || !src_copy || !opt_copy) {
    free(src_copy);
    free(opt_copy);
    clReleaseProgram(program);
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot cache the density program");
  }
  pnt_cl_user_program *u = &ctx->user_programs[ctx->user_count++];
  u->source = src_copy;
  u->options = opt_copy;
  u->program = program;
  *out = program;
  return PNT_OK;
}
