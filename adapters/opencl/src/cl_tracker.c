/* SPDX-License-Identifier: Apache-2.0 */
/* The OpenCL tracker: media upload and the transmittance launch. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cl_internal.h"
#include "pnt_cl_trace_params.h" /* kernels/: the kernel's scalar arguments */

#include <pnt/pnt_kernel.h>

#ifdef PNT_CL_HAVE_PNANOVDB
#define PNANOVDB_C
#include <nanovdb/PNanoVDB.h>
#endif

/* Must match the PM_* offsets of kernels/pnt_cl_media.cl. */
enum {
  PM_BOX_MIN = 0, PM_BOX_MAX = 3, PM_CONSTANT = 6, PM_RAMP_BASE = 7,
  PM_RAMP_GRAD = 8, PM_GAUSS_COUNT = 11, PM_GAUSS = 12, PM_SINE_MEAN = 92,
  PM_SINE_AMP = 93, PM_SINE_K = 94, PM_SINE_PHASE = 97, PM_VOXEL_RES = 98,
  PM_CLOUD_SCALE = 101, PM_CLOUD_FREQ = 102, PM_CLOUD_THRESHOLD = 103,
  PM_CLOUD_NOISE = 104, PM_CLOUD_OCTAVES = 105, PM_CLOUD_SEED = 106,
  PM_GRAD_POS = 107, PM_GRAD_NEG = 110, PM_COUNT = 113
};

struct pnt_cl_medium {
  pnt_cl_context *ctx;
  pnt_medium_kind kind;
  int nanovdb;   /* 1: voxels holds a NanoVDB float grid            */
  cl_mem params; /* PM_COUNT uints */
  cl_mem voxels; /* the voxel nodes, or one float                  */
  cl_program program; /* a renderer's density program (cached in the
                         context, not owned), or NULL for pnt's media */
};

static cl_uint float_bits(float f) {
  cl_uint u;
  memcpy(&u, &f, 4);
  return u;
}

static void pack_medium(const pnt_medium *m, cl_uint pm[PM_COUNT]) {
  memset(pm, 0, PM_COUNT * sizeof *pm);
  for (int k = 0; k < 3; ++k) {
    pm[PM_BOX_MIN + k] = float_bits(m->box_min[k]);
    pm[PM_BOX_MAX + k] = float_bits(m->box_max[k]);
    pm[PM_RAMP_GRAD + k] = float_bits(m->ramp_gradient[k]);
    pm[PM_SINE_K + k] = float_bits(m->sine_wavevector[k]);
    pm[PM_VOXEL_RES + k] = m->voxel_res[k];
    for (int h = 0; h < 16; ++h) {
      if (pnt_medium_gradients[h][k] > 0.0f) pm[PM_GRAD_POS + k] |= 1u << h;
      if (pnt_medium_gradients[h][k] < 0.0f) pm[PM_GRAD_NEG + k] |= 1u << h;
    }
  }
  pm[PM_CONSTANT] = float_bits(m->constant);
  pm[PM_RAMP_BASE] = float_bits(m->ramp_base);
  pm[PM_GAUSS_COUNT] = m->gaussian_count;
  for (uint32_t j = 0; j < m->gaussian_count && j < PNT_MEDIUM_MAX_GAUSSIANS; ++j) {
    const pnt_gaussian *g = &m->gaussians[j];
    for (int k = 0; k < 3; ++k) pm[PM_GAUSS + 5 * j + k] = float_bits(g->center[k]);
    pm[PM_GAUSS + 5 * j + 3] = float_bits(g->sigma);
    pm[PM_GAUSS + 5 * j + 4] = float_bits(g->amplitude);
  }
  pm[PM_SINE_MEAN] = float_bits(m->sine_mean);
  pm[PM_SINE_AMP] = float_bits(m->sine_amplitude);
  pm[PM_SINE_PHASE] = float_bits(m->sine_phase);
  pm[PM_CLOUD_SCALE] = float_bits(m->cloud_scale);
  pm[PM_CLOUD_FREQ] = float_bits(m->cloud_frequency);
  pm[PM_CLOUD_THRESHOLD] = float_bits(m->cloud_threshold);
  pm[PM_CLOUD_NOISE] = float_bits(m->cloud_noise_amplitude);
  pm[PM_CLOUD_OCTAVES] = m->cloud_octaves;
  pm[PM_CLOUD_SEED] = m->cloud_seed;
}

pnt_status pnt_cl_medium_create(pnt_cl_context *ctx, const pnt_medium *medium,
                                pnt_cl_medium **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  *out = NULL;
  if (!ctx || !medium)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "context or medium is NULL");
  if (pnt_medium_validate(medium) != PNT_OK)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "invalid medium: %s",
                       pnt_last_error_message());
  pnt_cl_medium *m = (pnt_cl_medium *)calloc(1, sizeof *m);
  if (!m) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate medium");
  m->ctx = ctx;
  m->kind = medium->kind;
  cl_uint pm[PM_COUNT];
  pack_medium(medium, pm);
  cl_int err;
  m->params = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                             sizeof pm, pm, &err);
  if (err == CL_SUCCESS) {
    float dummy = 0.0f;
    size_t bytes = 4;
    const void *src = &dummy;
    if (medium->kind == PNT_MEDIUM_VOXELS) {
      bytes = (size_t)medium->voxel_res[0] * medium->voxel_res[1] * medium->voxel_res[2] * 4u;
      src = medium->voxels;
    }
    m->voxels = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                               bytes, (void *)src, &err);
  }
  if (err != CL_SUCCESS) {
    pnt_cl_medium_destroy(m);
    return pnt_cl_report(err, "uploading the medium");
  }
  *out = m;
  return PNT_OK;
}

pnt_status pnt_cl_medium_create_nanovdb(pnt_cl_context *ctx, const void *grid,
                                        uint64_t size, pnt_cl_medium **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  *out = NULL;
  if (!ctx || !grid)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "context or grid is NULL");
#ifdef PNT_CL_HAVE_PNANOVDB
  if ((uintptr_t)grid % 4u != 0 || size < PNANOVDB_GRID_SIZE + PNANOVDB_TREE_SIZE)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                       "NanoVDB grid: misaligned or smaller than its header");
  pnanovdb_buf_t buf = pnanovdb_make_buf((uint32_t *)grid, size / 4u);
  pnanovdb_grid_handle_t g = {{0}};
  if (pnanovdb_grid_get_magic(buf, g) != PNANOVDB_MAGIC_NUMBER)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "not a NanoVDB grid (bad magic)");
  if (pnanovdb_grid_get_grid_type(buf, g) != PNANOVDB_GRID_TYPE_FLOAT)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NanoVDB grid: not a float grid");
  const uint64_t grid_size = pnanovdb_grid_get_grid_size(buf, g);
  if (grid_size > size)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                       "NanoVDB grid: %llu bytes given, the grid says %llu",
                       (unsigned long long)size, (unsigned long long)grid_size);
  pnt_cl_medium *m = (pnt_cl_medium *)calloc(1, sizeof *m);
  if (!m) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate medium");
  m->ctx = ctx;
  m->nanovdb = 1;
  cl_uint pm[PM_COUNT];
  memset(pm, 0, sizeof pm);
  cl_int err;
  m->params = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                             sizeof pm, pm, &err);
  if (err == CL_SUCCESS)
    m->voxels = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                               (size_t)grid_size, (void *)grid, &err);
  if (err != CL_SUCCESS) {
    pnt_cl_medium_destroy(m);
    return pnt_cl_report(err, "uploading the NanoVDB grid");
  }
  *out = m;
  return PNT_OK;
#else
  (void)size;
  return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION,
                     "pnt_opencl was built without NanoVDB's PNanoVDB.h");
#endif
}

/* The device copy of a renderer's density buffer: PNT_CL_BUFFER_HEADER
 * words (the payload's word count, then zeros: kernels/pnt_cl_user.cl),
 * then the payload, or one zero word when it is empty (a kernel argument
 * must be a valid buffer; an unchecked params[0] reads 0). */
#define PNT_CL_BUFFER_HEADER 16 /* must match kernels/pnt_cl_user.cl */
static cl_mem upload(pnt_cl_context *ctx, const void *bytes, size_t size, cl_int *err) {
  const size_t header = PNT_CL_BUFFER_HEADER * 4u;
  const size_t payload = bytes && size ? size : 4u;
  if (size / 4u > 0xffffffffu) {
    *err = CL_INVALID_BUFFER_SIZE;
    return NULL;
  }
  unsigned char *staged = (unsigned char *)calloc(1, header + payload);
  if (!staged) {
    *err = CL_OUT_OF_HOST_MEMORY;
    return NULL;
  }
  const cl_uint count = bytes ? (cl_uint)(size / 4u) : 0u;
  memcpy(staged, &count, sizeof count);
  if (bytes && size) memcpy(staged + header, bytes, size);
  cl_mem mem = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                              header + payload, staged, err);
  free(staged);
  return mem;
}

pnt_status pnt_cl_medium_create_source(pnt_cl_context *ctx,
                                       const pnt_cl_density_source *density,
                                       pnt_cl_medium **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  *out = NULL;
  if (!ctx || !density || !density->source || !*density->source)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "context or density source is NULL");
  if ((density->params_bytes && !density->params) || (density->data_bytes && !density->data))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "density buffer size without data");
  if (density->params_bytes % 4u || density->data_bytes % 4u)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                       "density buffers must be whole 32-bit words");
  cl_program program;
  pnt_status st = pnt_cl_get_user_program(ctx, density->source, density->build_options,
                                          &program);
  if (st != PNT_OK) return st;
  pnt_cl_medium *m = (pnt_cl_medium *)calloc(1, sizeof *m);
  if (!m) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate medium");
  m->ctx = ctx;
  m->program = program;
  cl_int err;
  m->params = upload(ctx, density->params, density->params_bytes, &err);
  if (err == CL_SUCCESS) m->voxels = upload(ctx, density->data, density->data_bytes, &err);
  if (err != CL_SUCCESS) {
    pnt_cl_medium_destroy(m);
    return pnt_cl_report(err, "uploading the density buffers");
  }
  *out = m;
  return PNT_OK;
}

void pnt_cl_medium_destroy(pnt_cl_medium *medium) {
  if (!medium) return;
  /* A stuck launch may still read these buffers: left to the driver. */
  if (medium->ctx->stuck_event && pnt_cl_context_ready(medium->ctx) != PNT_OK) {
    free(medium);
    return;
  }
  if (medium->params) clReleaseMemObject(medium->params);
  if (medium->voxels) clReleaseMemObject(medium->voxels);
  free(medium);
}

void pnt_cl_trace_desc_init(pnt_cl_trace_desc *desc) {
  if (!desc) return;
  desc->estimator = PNT_ESTIMATOR_RATIO;
  desc->mode = PNT_MAJORANT_FIXED;
  desc->walk_on = 1;
  desc->adaptive_floor = 0.1f;
}

static pnt_cl_program_id program_for(const pnt_cl_medium *m) {
  if (m->nanovdb) return PNT_CL_PROGRAM_TRACKER_NANOVDB;
  return (pnt_cl_program_id)(PNT_CL_PROGRAM_TRACKER_FIRST + (int)m->kind);
}

/* Face positions of the grid per axis (the formula of pnt's DDA). */
static float *face_table(const pnt_grid *grid, size_t *count) {
  pnt_grid_desc d;
  pnt_grid_get_desc(grid, &d);
  *count = d.resolution[0] + d.resolution[1] + d.resolution[2] + 3u;
  float *faces = (float *)malloc(*count * sizeof *faces);
  if (!faces) return NULL;
  size_t at = 0;
  for (int a = 0; a < 3; ++a) {
    const double lo = d.box_min[a], hi = d.box_max[a];
    for (uint32_t i = 0; i <= d.resolution[a]; ++i)
      faces[at++] = (float)(i == 0 ? lo : i >= d.resolution[a]
                              ? hi : lo + (hi - lo) * ((double)i / (double)d.resolution[a]));
  }
  return faces;
}

/* The caller's rays of one pnt_cl_estimate_transmittance call. */
typedef struct cl_ray_batch {
  const float *origins, *directions, *t_min, *t_max; /* t_*: may be NULL */
  size_t n;
} cl_ray_batch;

/* Host staging of the rays: t ranges (a rejected ray gets [0, 0] and
 * yields nothing on the device) and rng states. Returns 1 if a ray was
 * rejected (NaN/Inf origin or direction, bad t range). */
static int stage_rays(const cl_ray_batch *rays, const pnt_rng *rngs, float *t_range,
                      cl_uint *rng_state) {
  const float *origins = rays->origins, *directions = rays->directions;
  const float *t_min = rays->t_min, *t_max = rays->t_max;
  const size_t n = rays->n;
  int bad_ray = 0;
  for (size_t i = 0; i < n; ++i) {
    float a = t_min ? t_min[i] : 0.0f, b = t_max ? t_max[i] : INFINITY;
    int ok = isfinite(a) && !isnan(b) && b >= a;
    for (int k = 0; k < 3; ++k)
      ok = ok && isfinite(origins[3 * i + k]) && isfinite(directions[3 * i + k]);
    if (!ok) { /* yields nothing on the device; reported, estimate 0 */
      bad_ray = 1;
      a = b = 0.0f;
    }
    t_range[2 * i] = a;
    t_range[2 * i + 1] = b;
    rng_state[3 * i] = rngs[i].key0;
    rng_state[3 * i + 1] = rngs[i].key1;
    rng_state[3 * i + 2] = rngs[i].counter;
  }
  return bad_ray;
}

/* Advanced streams back to the caller; rejected rays' estimates are 0. */
static void finish_rays(const cl_ray_batch *rays, int bad_ray, const float *t_range,
                        const cl_uint *rng_state, pnt_rng *rngs, float *estimates) {
  const float *origins = rays->origins, *directions = rays->directions, *t_min = rays->t_min;
  for (size_t i = 0; i < rays->n; ++i) {
    rngs[i].counter = rng_state[3 * i + 2];
    if (t_range[2 * i] == 0.0f && t_range[2 * i + 1] == 0.0f && bad_ray) {
      /* a rejected ray (or an empty one, whose estimate is 1 anyway) */
      int ok = 1;
      for (int k = 0; k < 3; ++k)
        ok = ok && isfinite(origins[3 * i + k]) && isfinite(directions[3 * i + k]);
      if (!ok || (t_min && !isfinite(t_min[i]))) estimates[i] = 0.0f;
    }
  }
}

/* The scalar tracker's rule (pnt_estimate_transmittance): an estimate that
 * is not finite (FIXED mode, densities far above the majorant) becomes 0;
 * returns how many did. */
static size_t zero_overflowed(size_t n, float *estimates) {
  size_t overflowed = 0;
  for (size_t i = 0; i < n; ++i)
    if (!isfinite(estimates[i])) {
      estimates[i] = 0.0f;
      ++overflowed;
    }
  return overflowed;
}

/* The call's checks after the NULL ones: PNT_OK or an error; also TOO_LARGE
 * while the context is stuck past a deadline. */
static pnt_status check_call(const pnt_cl_recorder *rec, const pnt_cl_medium *medium,
                             const pnt_cl_trace_desc *desc, size_t n) {
  if (medium->ctx != rec->ctx)
    return pnt_fail(PNT_ERROR_MISMATCH, "medium and recorder use different contexts");
  if ((int)desc->estimator < 0 || desc->estimator > PNT_ESTIMATOR_ADAPTIVE_RATIO)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown estimator");
  if ((int)desc->mode < 0 || desc->mode > PNT_MAJORANT_PROGRESSIVE)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown majorant mode");
  if (!(desc->adaptive_floor > 0.0f && desc->adaptive_floor <= 1.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "adaptive_floor must be in (0, 1]");
  if (n > 0x7fffffffu) return pnt_fail(PNT_ERROR_TOO_LARGE, "too many rays");
  return n ? pnt_cl_context_ready(rec->ctx) : PNT_OK;
}

/* The rays' status once every estimate is set, the first that applies: a
 * rejected ray, the work bound (over_flags[i] != 0: estimate already 0),
 * an overflowed weight (zeroed here). */
static pnt_status rays_status(size_t n, int bad_ray, const float *over_flags,
                              float *estimates) {
  size_t over_budget = 0;
  for (size_t i = 0; i < n; ++i) over_budget += over_flags[i] != 0.0f;
  const size_t overflowed = zero_overflowed(n, estimates);
  if (bad_ray)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                       "invalid ray (NaN/Inf origin or direction, or bad t range)");
  if (over_budget)
    return pnt_fail(PNT_ERROR_TOO_LARGE,
                       "%zu ray(s) need more than PNT_TRACKER_MAX_EXPECTED_STEPS expected "
                       "tentative steps (zero or tiny direction with an infinite or huge t "
                       "range, or an outlier majorant): stopped, estimate 0", over_budget);
  if (overflowed)
    return pnt_fail(PNT_ERROR_OUT_OF_RANGE,
                       "transmittance weight overflowed on %zu ray(s) (densities far above "
                       "the fixed majorant): estimate set to 0", overflowed);
  return PNT_OK;
}

/* The kernel compares the trackers' enums against pnt_kernel.h's ids:
 * the two lists must not drift apart. */
_Static_assert(PNT_K_EST_RATIO == PNT_ESTIMATOR_RATIO &&
                   PNT_K_EST_TRACK_LENGTH == PNT_ESTIMATOR_TRACK_LENGTH &&
                   PNT_K_EST_RESIDUAL_RATIO == PNT_ESTIMATOR_RESIDUAL_RATIO &&
                   PNT_K_EST_ADAPTIVE_RATIO == PNT_ESTIMATOR_ADAPTIVE_RATIO,
               "estimator ids: pnt_kernel.h and pnt_trackers.h differ");
_Static_assert(PNT_K_MODE_FIXED == PNT_MAJORANT_FIXED &&
                   PNT_K_MODE_CLAMPED == PNT_MAJORANT_CLAMPED &&
                   PNT_K_MODE_PROGRESSIVE == PNT_MAJORANT_PROGRESSIVE,
               "mode ids: pnt_kernel.h and pnt_trackers.h differ");

/* The transmittance kernel's scalars (pnt_cl_trace_params.h). */
static pnt_cl_trace_params trace_params(cl_uint n32, const pnt_cl_recorder *rec,
                                        const pnt_cl_trace_desc *desc) {
  pnt_grid_desc gd;
  pnt_grid_get_desc(rec->grid, &gd);
  pnt_cl_trace_params p;
  memset(&p, 0, sizeof p);
  for (int a = 0; a < 3; ++a) {
    p.box_min[a] = gd.box_min[a];
    p.box_max[a] = gd.box_max[a];
    p.res[a] = (pnt_cl_i32)gd.resolution[a];
  }
  p.n = n32;
  p.cell_count = rec->cell_count;
  p.estimator = (pnt_cl_i32)desc->estimator;
  p.mode = (pnt_cl_i32)desc->mode;
  p.walk_on = desc->walk_on ? 1 : 0;
  p.adaptive_floor = desc->adaptive_floor;
  p.initial_majorant = pnt_grid_initial_majorant(rec->grid);
  /* The scalar trackers' work bound, compared in float as they do. */
  p.max_work = (float)PNT_TRACKER_MAX_EXPECTED_STEPS;
  return p;
}

/* The transmittance kernel's arguments (order of pnt_cl_tracker.cl):
 * rays = origins, directions, t ranges, rng states. Every clSetKernelArg
 * is checked (pnt_cl_args): PNT_OK or the first failure's status. */
static pnt_status set_tracker_args(cl_kernel kernel, const cl_mem rays[4], cl_mem b_est,
                                   cl_mem b_faces, const pnt_cl_recorder *rec,
                                   const pnt_cl_medium *medium,
                                   const pnt_cl_trace_params *params) {
  pnt_cl_args a;
  pnt_cl_args_begin(&a, kernel);
  pnt_cl_arg(&a, sizeof(cl_mem), &rays[0]);
  pnt_cl_arg(&a, sizeof(cl_mem), &rays[1]);
  pnt_cl_arg(&a, sizeof(cl_mem), &rays[2]);
  pnt_cl_arg(&a, sizeof(cl_mem), &rays[3]);
  pnt_cl_arg(&a, sizeof(cl_mem), &b_est);
  pnt_cl_arg(&a, sizeof(cl_mem), &medium->params);
  pnt_cl_arg(&a, sizeof(cl_mem), &medium->voxels);
  pnt_cl_arg(&a, sizeof(cl_mem), &rec->majorants);
  pnt_cl_arg(&a, sizeof(cl_mem), &b_faces);
  pnt_cl_arg(&a, sizeof(cl_mem), &rec->max_bits);
  pnt_cl_arg(&a, sizeof(cl_mem), &rec->group_counts);
  pnt_cl_arg(&a, sizeof *params, params);
  return pnt_cl_args_status(&a, "pnt_cl_transmittance");
}

/* The kernel's outputs back: estimates, then the two indicator lengths and
 * the work-bound flag per ray (same buffer: `lengths` gets 3n floats), and
 * the advanced rng counters (blocking: the queue is in order, so all are
 * there on return). */
static cl_int read_results(cl_command_queue queue, cl_mem b_est, cl_mem b_rng, size_t n,
                           float *estimates, float *lengths, cl_uint *rng_state) {
  cl_int err = clEnqueueReadBuffer(queue, b_est, CL_FALSE, 0, n * 4, estimates, 0, NULL, NULL);
  if (err == CL_SUCCESS)
    err = clEnqueueReadBuffer(queue, b_est, CL_FALSE, n * 4, n * 12, lengths, 0, NULL, NULL);
  if (err == CL_SUCCESS)
    err = clEnqueueReadBuffer(queue, b_rng, CL_TRUE, 0, n * 12, rng_state, 0, NULL, NULL);
  return err;
}

/* The indicator's per-ray lengths (ray parameter units, after the estimates
 * in the kernel's output) into the device counts: x |direction|, in double,
 * as the scalar tracker's pnt_tr_finish. */
static void add_ray_paths(pnt_cl_recorder *rec, const float *directions, size_t n,
                          const float *lengths) {
  for (size_t i = 0; i < n; ++i) {
    const double dx = directions[3 * i], dy = directions[3 * i + 1], dz = directions[3 * i + 2];
    const double scale = sqrt(dx * dx + dy * dy + dz * dz);
    rec->counts.path_length += (double)lengths[i] * scale;
    rec->counts.initial_path_length += (double)lengths[n + i] * scale;
  }
}

pnt_status pnt_cl_estimate_transmittance(pnt_cl_recorder *rec,
                                         const pnt_cl_medium *medium,
                                         const pnt_cl_trace_desc *desc,
                                         const float *origins,
                                         const float *directions,
                                         const float *t_min, const float *t_max,
                                         size_t n, pnt_rng *rngs,
                                         float *estimates) {
  if (!rec || !medium || !desc || (n && (!origins || !directions || !rngs || !estimates)))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument");
  pnt_status st = check_call(rec, medium, desc, n);
  if (st != PNT_OK || n == 0) return st;
  if (!rec->in_pass && (st = pnt_cl_recorder_begin_pass(rec)) != PNT_OK) return st;
  pnt_cl_context *ctx = rec->ctx;
  cl_program program = medium->program;
  if (!program && (st = pnt_cl_get_program(ctx, program_for(medium), &program)) != PNT_OK)
    return st;
  const size_t local = pnt_cl_local_size(ctx);
  const size_t groups = (n + local - 1) / local;
  if ((st = pnt_cl_recorder_reserve_groups(rec, groups)) != PNT_OK) return st;

  /* Host staging: t ranges (2 per ray; then the kernel's 2 lengths and
   * work-bound flag per ray) and rng states. */
  float *t_range = (float *)malloc(n * 5 * sizeof(float));
  cl_uint *rng_state = (cl_uint *)malloc(n * 3 * sizeof(cl_uint));
  size_t n_faces = 0;
  float *faces = face_table(rec->grid, &n_faces);
  if (!t_range || !rng_state || !faces) {
    free(t_range);
    free(rng_state);
    free(faces);
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "staging buffers");
  }
  const cl_ray_batch batch = {origins, directions, t_min, t_max, n};
  const int bad_ray = stage_rays(&batch, rngs, t_range, rng_state);
  cl_int err;
  cl_kernel kernel = clCreateKernel(program, "pnt_cl_transmittance", &err);
  cl_mem b_o = NULL, b_d = NULL, b_t = NULL, b_rng = NULL, b_est = NULL, b_faces = NULL;
  if (err == CL_SUCCESS)
    b_o = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 12,
                         (void *)origins, &err);
  if (err == CL_SUCCESS)
    b_d = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 12,
                         (void *)directions, &err);
  if (err == CL_SUCCESS)
    b_t = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 8,
                         t_range, &err);
  if (err == CL_SUCCESS)
    b_rng = clCreateBuffer(ctx->context, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, n * 12,
                           rng_state, &err);
  if (err == CL_SUCCESS)
    b_est = clCreateBuffer(ctx->context, CL_MEM_WRITE_ONLY, n * 16, NULL, &err);
  if (err == CL_SUCCESS)
    b_faces = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                             n_faces * 4, faces, &err);
  if (err == CL_SUCCESS) {
    const cl_mem rays[4] = {b_o, b_d, b_t, b_rng};
    const pnt_cl_trace_params params = trace_params((cl_uint)n, rec, desc);
    st = set_tracker_args(kernel, rays, b_est, b_faces, rec, medium, &params);
    const size_t global = groups * local;
    cl_event done = NULL;
    if (st == PNT_OK)
      err = clEnqueueNDRangeKernel(ctx->queue, kernel, 1, NULL, &global, &local, 0,
                                   NULL, &done);
    if (st == PNT_OK && err == CL_SUCCESS) {
      /* At most the context's deadline: a renderer's pnt_density may not
       * return. Past it the context keeps the launch's kernel and buffers. */
      const cl_mem mems[6] = {b_o, b_d, b_t, b_rng, b_est, b_faces};
      st = pnt_cl_wait(ctx, done, kernel, mems, 6, "the transmittance kernel");
      if (st == PNT_ERROR_TOO_LARGE) { /* the context holds them now */
        kernel = NULL;
        b_o = b_d = b_t = b_rng = b_est = b_faces = NULL;
      }
    }
    if (err == CL_SUCCESS && st == PNT_OK)
      err = read_results(ctx->queue, b_est, b_rng, n, estimates, t_range + 2 * n, rng_state);
  }
  if (st != PNT_OK) {
    /* an argument, past the deadline or failed on the device: its message */
  } else if (err != CL_SUCCESS) {
    st = pnt_cl_report(err, "transmittance kernel");
  } else {
    finish_rays(&batch, bad_ray, t_range, rng_state, rngs, estimates);
    st = pnt_cl_recorder_collect_counts(rec, groups);
    add_ray_paths(rec, directions, n, t_range + 2 * n);
    const pnt_status rays_st = rays_status(n, bad_ray, t_range + 4 * n, estimates);
    if (st == PNT_OK) st = rays_st;
  }
  if (b_o) clReleaseMemObject(b_o);
  if (b_d) clReleaseMemObject(b_d);
  if (b_t) clReleaseMemObject(b_t);
  if (b_rng) clReleaseMemObject(b_rng);
  if (b_est) clReleaseMemObject(b_est);
  if (b_faces) clReleaseMemObject(b_faces);
  if (kernel) clReleaseKernel(kernel);
  free(t_range);
  free(rng_state);
  free(faces);
  return st;
}

int pnt_cl_has_nanovdb(void) {
#ifdef PNT_CL_HAVE_PNANOVDB
  return pnt_cl_source_pnanovdb[0] != '\0';
#else
  return 0;
#endif
}
