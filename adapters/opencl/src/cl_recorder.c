/* SPDX-License-Identifier: Apache-2.0 */
/* Device recorder: majorant upload, per-cell max-density buffer, merge. */
#include <stdlib.h>
#include <string.h>

#include "cl_internal.h"

pnt_status pnt_cl_recorder_create(pnt_cl_context *ctx, const pnt_grid *grid,
                                  pnt_cl_recorder **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  *out = NULL;
  if (!ctx || !grid)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "context or grid is NULL");
  pnt_cl_recorder *rec = (pnt_cl_recorder *)calloc(1, sizeof *rec);
  if (!rec) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate recorder");
  rec->ctx = ctx;
  rec->grid = grid;
  rec->cell_count = pnt_grid_cell_count(grid);
  const size_t bytes = (size_t)rec->cell_count * 4u;
  cl_int err, err2;
  rec->majorants = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY, bytes, NULL, &err);
  rec->max_bits = clCreateBuffer(ctx->context, CL_MEM_READ_WRITE, bytes, NULL, &err2);
  if (err != CL_SUCCESS || err2 != CL_SUCCESS) {
    pnt_cl_recorder_destroy(rec);
    return pnt_cl_report(err != CL_SUCCESS ? err : err2,
                         "cannot allocate %zu bytes on the device", 2 * bytes);
  }
  *out = rec;
  return PNT_OK;
}

void pnt_cl_recorder_destroy(pnt_cl_recorder *rec) {
  if (!rec) return;
  /* A stuck launch may still write these buffers: left to the driver. */
  if (rec->ctx->stuck_event && pnt_cl_context_ready(rec->ctx) != PNT_OK) {
    free(rec);
    return;
  }
  if (rec->majorants) clReleaseMemObject(rec->majorants);
  if (rec->max_bits) clReleaseMemObject(rec->max_bits);
  if (rec->group_counts) clReleaseMemObject(rec->group_counts);
  free(rec);
}

pnt_status pnt_cl_recorder_begin_pass(pnt_cl_recorder *rec) {
  if (!rec) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "recorder is NULL");
  pnt_status st = pnt_cl_context_ready(rec->ctx);
  if (st != PNT_OK) return st;
  const size_t bytes = (size_t)rec->cell_count * 4u;
  const cl_uint zero = 0;
  cl_int err = clEnqueueWriteBuffer(rec->ctx->queue, rec->majorants, CL_TRUE, 0,
                                    bytes, pnt_grid_majorants(rec->grid), 0,
                                    NULL, NULL);
  if (err == CL_SUCCESS)
    err = clEnqueueFillBuffer(rec->ctx->queue, rec->max_bits, &zero, sizeof zero,
                              0, bytes, 0, NULL, NULL);
  if (err == CL_SUCCESS) err = clFinish(rec->ctx->queue);
  if (err != CL_SUCCESS)
    return pnt_cl_report(err, "uploading majorants");
  memset(&rec->counts, 0, sizeof rec->counts);
  rec->in_pass = 1;
  return PNT_OK;
}

pnt_status pnt_cl_recorder_read_max_densities(pnt_cl_recorder *rec, float *out,
                                              uint64_t n_cells) {
  if (!rec || !out)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "recorder or out is NULL");
  if (n_cells != rec->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "%llu cells asked, grid has %u",
                       (unsigned long long)n_cells, rec->cell_count);
  if (!rec->in_pass) {
    memset(out, 0, (size_t)n_cells * 4u);
    return PNT_OK;
  }
  pnt_status st = pnt_cl_context_ready(rec->ctx);
  if (st != PNT_OK) return st;
  /* The buffer holds float bits; non-negative floats read back as is. */
  cl_int err = clEnqueueReadBuffer(rec->ctx->queue, rec->max_bits, CL_TRUE, 0,
                                   (size_t)n_cells * 4u, out, 0, NULL, NULL);
  if (err != CL_SUCCESS)
    return pnt_cl_report(err, "reading the max-density buffer");
  return PNT_OK;
}

pnt_status pnt_cl_recorder_end_pass(pnt_cl_recorder *rec,
                                    pnt_pass_stats *stats) {
  if (!rec) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "recorder is NULL");
  float *max_density = (float *)malloc((size_t)rec->cell_count * 4u);
  if (!max_density)
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate readback");
  pnt_status st =
      pnt_cl_recorder_read_max_densities(rec, max_density, rec->cell_count);
  if (st == PNT_OK) {
    st = pnt_grid_end_pass_dense((pnt_grid *)rec->grid, max_density,
                                 rec->cell_count, &rec->counts, stats);
    if (st != PNT_OK)
      pnt_fail(st, "pnt_grid_end_pass_dense: %s", pnt_last_error_message());
  }
  free(max_density);
  if (st == PNT_OK) {
    rec->in_pass = 0;
    memset(&rec->counts, 0, sizeof rec->counts);
  }
  return st;
}

void pnt_cl_recorder_get_counts(const pnt_cl_recorder *rec,
                                pnt_recorder_counts *counts) {
  if (rec && counts) *counts = rec->counts;
}

pnt_status pnt_cl_recorder_reserve_groups(pnt_cl_recorder *rec,
                                          size_t n_groups) {
  if (n_groups <= rec->group_capacity) return PNT_OK;
  if (rec->group_counts) clReleaseMemObject(rec->group_counts);
  cl_int err;
  rec->group_counts = clCreateBuffer(rec->ctx->context, CL_MEM_READ_WRITE,
                                     n_groups * 3u * 4u, NULL, &err);
  if (err != CL_SUCCESS) {
    rec->group_counts = NULL;
    rec->group_capacity = 0;
    return pnt_cl_report(err, "group counts");
  }
  rec->group_capacity = n_groups;
  return PNT_OK;
}

pnt_status pnt_cl_recorder_collect_counts(pnt_cl_recorder *rec,
                                          size_t n_groups) {
  cl_uint *host = (cl_uint *)malloc(n_groups * 3u * 4u);
  if (!host) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "group counts readback");
  cl_int err = clEnqueueReadBuffer(rec->ctx->queue, rec->group_counts, CL_TRUE, 0,
                                   n_groups * 3u * 4u, host, 0, NULL, NULL);
  if (err == CL_SUCCESS) {
    for (size_t g = 0; g < n_groups; ++g) {
      rec->counts.evaluations += host[3 * g + 0];
      rec->counts.clamps += host[3 * g + 1];
      rec->counts.invalid += host[3 * g + 2];
    }
  }
  free(host);
  if (err != CL_SUCCESS)
    return pnt_cl_report(err, "reading group counts");
  return PNT_OK;
}

pnt_status pnt_cl_recorder_clamp_values(pnt_cl_recorder *rec,
                                        const uint32_t *cells,
                                        const float *densities, size_t n,
                                        float *clamped) {
  if (!rec || (n && (!cells || !densities)))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument");
  if (n == 0) return PNT_OK;
  if (n > 0xffffffffu) return pnt_fail(PNT_ERROR_TOO_LARGE, "n too large");
  pnt_status st = pnt_cl_context_ready(rec->ctx);
  if (st != PNT_OK) return st;
  if (!rec->in_pass && (st = pnt_cl_recorder_begin_pass(rec)) != PNT_OK) return st;
  pnt_cl_context *ctx = rec->ctx;
  cl_program program;
  if ((st = pnt_cl_get_program(ctx, PNT_CL_PROGRAM_RECORD, &program)) != PNT_OK)
    return st;
  const size_t local = pnt_cl_local_size(ctx);
  const size_t groups = (n + local - 1) / local;
  if ((st = pnt_cl_recorder_reserve_groups(rec, groups)) != PNT_OK) return st;
  cl_int err;
  cl_kernel kernel = clCreateKernel(program, "pnt_cl_clamp_values", &err);
  if (err != CL_SUCCESS)
    return pnt_cl_report(err, "clCreateKernel(pnt_cl_clamp_values)");
  cl_mem in_cells = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                   n * 4u, (void *)cells, &err);
  cl_mem in_dens = err ? NULL : clCreateBuffer(ctx->context,
                                    CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 4u,
                                    (void *)densities, &err);
  cl_mem out = err ? NULL : clCreateBuffer(ctx->context, CL_MEM_WRITE_ONLY,
                                           n * 4u, NULL, &err);
  if (err == CL_SUCCESS) {
    const cl_uint n32 = (cl_uint)n, cell_count = rec->cell_count;
    pnt_cl_args a;
    pnt_cl_args_begin(&a, kernel);
    pnt_cl_arg(&a, sizeof(cl_mem), &in_cells);
    pnt_cl_arg(&a, sizeof(cl_mem), &in_dens);
    pnt_cl_arg(&a, sizeof(cl_mem), &out);
    pnt_cl_arg(&a, sizeof n32, &n32);
    pnt_cl_arg(&a, sizeof(cl_mem), &rec->majorants);
    pnt_cl_arg(&a, sizeof cell_count, &cell_count);
    pnt_cl_arg(&a, sizeof(cl_mem), &rec->max_bits);
    pnt_cl_arg(&a, sizeof(cl_mem), &rec->group_counts);
    st = pnt_cl_args_status(&a, "pnt_cl_clamp_values");
    const size_t global = groups * local;
    if (st == PNT_OK)
      err = clEnqueueNDRangeKernel(ctx->queue, kernel, 1, NULL, &global, &local,
                                   0, NULL, NULL);
    if (err == CL_SUCCESS && clamped)
      err = clEnqueueReadBuffer(ctx->queue, out, CL_TRUE, 0, n * 4u, clamped, 0,
                                NULL, NULL);
  }
  if (st != PNT_OK) {
    /* an argument failed: pnt_cl_args_status's message */
  } else if (err != CL_SUCCESS) {
    st = pnt_cl_report(err, "clamp kernel");
  } else {
    st = pnt_cl_recorder_collect_counts(rec, groups);
  }
  if (in_cells) clReleaseMemObject(in_cells);
  if (in_dens) clReleaseMemObject(in_dens);
  if (out) clReleaseMemObject(out);
  clReleaseKernel(kernel);
  return st;
}
