/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_opencl.h — pnt's trackers as OpenCL C 1.2 kernels (PoCL on a CPU, or
 * any GPU OpenCL driver), host API in C.
 *
 * Three objects, mirroring the core:
 *   pnt_cl_context   an OpenCL device + queue and the kernel programs built
 *                    for it. Programs are built once, on first use, and
 *                    cached in the context; build errors come back as a
 *                    status + the compiler's log (pnt_cl_context_build_log).
 *   pnt_cl_recorder  the device side of one pass for one pnt_grid: the
 *                    grid's majorants uploaded from pnt_grid_majorants(), a
 *                    per-cell largest-density buffer the kernels fill (work-
 *                    group local tables merged with atomic_max on the float
 *                    bits) and the evaluation/clamp/invalid counts. At the
 *                    pass boundary pnt_cl_recorder_end_pass() reads it back
 *                    and hands it to pnt_grid_end_pass_dense().
 *   pnt_cl_medium    a density on the device: the renderer's own OpenCL C
 *                    (pnt_cl_medium_create_source), a pnt_medium
 *                    (pnt_media.h) or a NanoVDB float grid.
 *
 * A pass on the device:
 *   pnt_cl_recorder_begin_pass(rec);            // uploads the majorants
 *   pnt_cl_transmittance(ctx, medium, rec, ...) // any number of batches
 *   pnt_cl_recorder_end_pass(rec, &stats);      // merge + raise, on the host
 *
 * Threading: a context, and everything made from it, is used by one host
 * thread at a time. Errors: every call returns a pnt_status; the message is
 * pnt's one per-thread channel, pnt_last_error_message(). A failed OpenCL
 * call is reported by its error code, the message naming the call, the
 * code's name and its value: out of device or host memory/resources ->
 * OUT_OF_MEMORY; an invalid handle, argument or kernel -> INVALID_ARGUMENT;
 * a size past the device's limits -> TOO_LARGE; a program that does not
 * build -> CORRUPT_DATA; no device or compiler -> UNSUPPORTED_VERSION;
 * anything else (e.g. a kernel that failed on the device) -> IO. The
 * per-call lists below name the statuses a call returns by itself.
 */
#ifndef PNT_OPENCL_H
#define PNT_OPENCL_H

#include <pnt/pnt.h>

#include <pnt/pnt_media.h>
#include <pnt/pnt_trackers.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pnt_cl_context pnt_cl_context;
typedef struct pnt_cl_recorder pnt_cl_recorder;

/* Which device to open. Fill with pnt_cl_context_desc_init(). */
typedef struct pnt_cl_context_desc {
  int prefer_gpu;                /* 1 (default): a GPU if there is one      */
  const char *platform_contains; /* NULL or a substring of the platform name*/
  const char *device_contains;   /* NULL or a substring of the device name  */
  const char *build_options;     /* NULL or extra options for every build,
                                    any length (passed whole)              */
} pnt_cl_context_desc;

/* Defaults: prefer a GPU, any platform and device; the environment
 * variables PNT_CL_PLATFORM / PNT_CL_DEVICE, if set, fill the substrings. */
void pnt_cl_context_desc_init(pnt_cl_context_desc *desc);

/* Opens a device. Errors: INVALID_ARGUMENT, UNSUPPORTED_VERSION (no OpenCL
 * platform or no matching device), OUT_OF_MEMORY. */
pnt_status pnt_cl_context_create(const pnt_cl_context_desc *desc,
                                 pnt_cl_context **out);

/* Frees the context and its cached programs; NULL is a no-op. Destroy its
 * recorders and media first. */
void pnt_cl_context_destroy(pnt_cl_context *ctx);

/* The device's name and the platform's name (static per context). */
const char *pnt_cl_context_device_name(const pnt_cl_context *ctx);
const char *pnt_cl_context_platform_name(const pnt_cl_context *ctx);

/* 1 if the device is a GPU. */
int pnt_cl_context_is_gpu(const pnt_cl_context *ctx);

/* The log of the last failed program build ("" if none failed). */
const char *pnt_cl_context_build_log(const pnt_cl_context *ctx);

/* Number of program builds done so far (to check the cache). */
unsigned pnt_cl_context_build_count(const pnt_cl_context *ctx);

/* ---- Deadline on device work -------------------------------------------
 * OpenCL 1.2 cannot stop a running kernel, and a renderer's density
 * (pnt_cl_medium_create_source) may loop forever. So the host waits for a
 * tracker launch at most the context's deadline (default
 * PNT_CL_DEFAULT_DEADLINE_S; one pnt_cl_estimate_transmittance call is one
 * launch: size the batches to fit). Past it the call returns TOO_LARGE
 * ("did not finish within the context's deadline"), writes no estimate and
 * advances no stream; the kernel may go on running (on PoCL a CPU thread
 * keeps spinning), and until it ends the context is stuck: every call that
 * would queue device work returns TOO_LARGE at once instead of blocking
 * (pnt_cl_context_is_stuck says so). If the launch does end later, the
 * context is usable again, and the open pass holds what it recorded (begin
 * a new pass to drop it). Destroying a stuck context, its recorders and
 * media never waits: their OpenCL objects are left to the driver (leaked)
 * and host memory is freed. */
#define PNT_CL_DEFAULT_DEADLINE_S 60.0

/* Sets the deadline in seconds (> 0; INFINITY: wait forever). Errors:
 * INVALID_ARGUMENT (NULL, NaN, <= 0). */
pnt_status pnt_cl_context_set_deadline(pnt_cl_context *ctx, double seconds);
/* The deadline in seconds (PNT_CL_DEFAULT_DEADLINE_S for NULL). */
double pnt_cl_context_deadline(const pnt_cl_context *ctx);
/* 1 while a launch that passed its deadline still runs (the context then
 * refuses device work), else 0; releases such a launch once it has ended. */
int pnt_cl_context_is_stuck(pnt_cl_context *ctx);

/* Builds a program from the caller's OpenCL C source (plus the context's
 * build options) and discards it: a way to check extra device code, and the
 * path the tests use to see a build error come back as a status. Errors:
 * INVALID_ARGUMENT, CORRUPT_DATA (the compiler rejected the source; the log
 * is in pnt_cl_context_build_log). */
pnt_status pnt_cl_context_check_source(pnt_cl_context *ctx, const char *source,
                                       const char *options);

/* ---- Device recorder ---------------------------------------------------- */

/* Creates the device side of passes over `grid` (which must outlive it).
 * Errors: INVALID_ARGUMENT, OUT_OF_MEMORY (device allocation). */
pnt_status pnt_cl_recorder_create(pnt_cl_context *ctx, const pnt_grid *grid,
                                  pnt_cl_recorder **out);
void pnt_cl_recorder_destroy(pnt_cl_recorder *rec);

/* Starts a pass: uploads the grid's majorants, clears the per-cell buffer
 * and counts. Kernels called without it start a pass themselves. */
pnt_status pnt_cl_recorder_begin_pass(pnt_cl_recorder *rec);

/* Ends the pass: reads the per-cell largest densities and the counts back
 * and calls pnt_grid_end_pass_dense() on the grid (so the raised majorants
 * are exactly those CPU recorders would give for the same densities). The
 * grid must not be in use by CPU recorders meanwhile. stats may be NULL. */
pnt_status pnt_cl_recorder_end_pass(pnt_cl_recorder *rec,
                                    pnt_pass_stats *stats);

/* Counts of the pass so far (evaluations, clamps, invalid; dropped is 0:
 * the device never drops a record). */
void pnt_cl_recorder_get_counts(const pnt_cl_recorder *rec,
                                pnt_recorder_counts *counts);

/* Copies the pass's per-cell largest densities so far (cell_count floats,
 * 0 = not exceeded) into out. */
pnt_status pnt_cl_recorder_read_max_densities(pnt_cl_recorder *rec, float *out,
                                              uint64_t n_cells);

/* Runs the device clamp on n given (cell, density) pairs — pnt_clamp_n on
 * the device — writing the clamped values to `clamped` (may be NULL). For
 * tests and for renderers that evaluate densities elsewhere. */
pnt_status pnt_cl_recorder_clamp_values(pnt_cl_recorder *rec,
                                        const uint32_t *cells,
                                        const float *densities, size_t n,
                                        float *clamped);

/* ---- Media and the tracker ---------------------------------------------- */

typedef struct pnt_cl_medium pnt_cl_medium;

/* Uploads a pnt_medium (pnt_media.h; its voxels too) to the device. The
 * device evaluates the same formulas as pnt_medium_density. Errors:
 * INVALID_ARGUMENT (NULL, pnt_medium_validate fails), OUT_OF_MEMORY. */
pnt_status pnt_cl_medium_create(pnt_cl_context *ctx, const pnt_medium *medium,
                                pnt_cl_medium **out);
/* Uploads a NanoVDB float grid (a fog volume) as the density: `grid` is
 * the bytes of one grid as NanoVDB holds it in memory (GridHandle::data(),
 * `size` = GridHandle::size() or more). On the device PNanoVDB.h reads it;
 * the density is pnt_vdb_density()'s (adapters/vdb): world -> index with
 * the grid's float map, trilinear over the 8 voxels, max(0, .).
 * Errors: INVALID_ARGUMENT (NULL, not a NanoVDB float grid, size too
 * small), UNSUPPORTED_VERSION (built without PNanoVDB.h), OUT_OF_MEMORY. */
pnt_status pnt_cl_medium_create_nanovdb(pnt_cl_context *ctx, const void *grid,
                                        uint64_t size, pnt_cl_medium **out);

/* A renderer-owned density on the device. `source` is OpenCL C 1.2 that
 * defines the tracker's one density entry point, with exactly this
 * signature:
 *
 *   float pnt_density(__global const uint *params,
 *                     __global const float *data, float3 p);
 *
 * p is the world-space point (the rays' units); params and data are device
 * copies of the two host buffers below (cast them as needed, e.g.
 * as_float(params[i]) or (__global const my_struct *)params). It returns
 * the extinction at p; NaN/negative count as invalid and become 0, +Inf the
 * majorant, as on the CPU. pnt's own media are defined the same way
 * (kernels/pnt_cl_media.cl). Identifiers starting with pnt_ are reserved
 * except pnt_density itself.
 *
 * What pnt_density may do (it runs on the device, unchecked by the host):
 *   - read params[0 .. params_bytes/4) and data[0 .. data_bytes/4), nothing
 *     else: an out-of-bounds read is undefined (PoCL: the worker thread,
 *     and the process, may crash). pnt provides the counts and checked
 *     reads, which return 0 past the end (kernels/pnt_cl_user.cl):
 *       uint  pnt_params_count(params), pnt_data_count(data)   (words)
 *       uint  pnt_param(params, i)     float pnt_data(data, i)
 *     use them for any index computed from p or from the buffers;
 *   - return in bounded time: no endless loops (the host's deadline above
 *     turns one into TOO_LARGE and a stuck context, it cannot stop it);
 *   - not write to params or data (they are read-only), no printf, no
 *     barriers, no atomics: it is called per work-item, at points that
 *     differ between work-items;
 *   - be pure: the same p gives the same value (the estimators assume a
 *     fixed medium within a call).
 *
 * pnt compiles the source into the tracker program (its RNG, recorder and
 * estimators around it) once per context and (source, build_options): a
 * second medium with the same source reuses the built program (see
 * pnt_cl_context_build_count).
 * Zero-initialise it (`= {0}` in C, `{}` in C++) before setting fields, so
 * a field you leave out means its documented default (NULL / 0).
 */
typedef struct pnt_cl_density_source {
  const char *source;        /* OpenCL C defining pnt_density, NUL-ended   */
  const char *build_options; /* NULL or extra options (e.g. "-DMY_SCALE=2"),
                                any length: passed whole to the compiler  */
  const void *params;        /* params_bytes bytes (a multiple of 4), or
                                NULL/0: a buffer holding one zero           */
  size_t params_bytes;
  const void *data;          /* data_bytes bytes (a multiple of 4), or NULL */
  size_t data_bytes;
} pnt_cl_density_source;

/* Builds (or finds in the cache) the tracker program around
 * density->source and uploads its buffers (copied: the host memory may be
 * freed after the call). The medium is then used like pnt's own with
 * pnt_cl_estimate_transmittance. Errors: INVALID_ARGUMENT (NULL or empty
 * source, sizes not multiples of 4, size without data), CORRUPT_DATA (the
 * compiler rejected the source: the compiler's log is in
 * pnt_cl_context_build_log, its start in the error message),
 * OUT_OF_MEMORY. */
pnt_status pnt_cl_medium_create_source(pnt_cl_context *ctx,
                                       const pnt_cl_density_source *density,
                                       pnt_cl_medium **out);

/* 1 if this build has the NanoVDB density (PNanoVDB.h was found). */
int pnt_cl_has_nanovdb(void);

void pnt_cl_medium_destroy(pnt_cl_medium *medium);

/* How to trace: the fields of pnt_tracker that matter on the device. */
typedef struct pnt_cl_trace_desc {
  pnt_transmittance_estimator estimator; /* RATIO, TRACK_LENGTH (delta),
                                            RESIDUAL_RATIO (control m/2),
                                            ADAPTIVE_RATIO               */
  pnt_majorant_mode mode;                /* FIXED, CLAMPED, PROGRESSIVE  */
  int walk_on;                           /* default 1                    */
  float adaptive_floor;                  /* default 0.1                  */
} pnt_cl_trace_desc;

void pnt_cl_trace_desc_init(pnt_cl_trace_desc *desc);

/* Transmittance of n rays (origins/directions: 3 floats per ray; t_min and
 * t_max may be NULL for 0 and +INFINITY), one work-item per ray, against the
 * majorants uploaded by pnt_cl_recorder_begin_pass (called for you if no
 * pass is open). rngs[i] is ray i's stream and advances exactly as the
 * scalar tracker's would. PROGRESSIVE records into the device recorder;
 * every mode adds evaluations / exceeded ("clamps") / invalid counts to it,
 * and the bias indicator: path_length / initial_path_length of its counts
 * (what pnt_cl_recorder_end_pass hands to pnt_grid_end_pass_dense) gain the
 * majorant path each ray walked (world length, up to the collision or the
 * settled weight, like the scalar tracker's pnt_tracker_counts) and its part
 * in cells still at the grid's initial majorant.
 * Learning grids (pnt_grid_set_learning): not supported yet. The device
 * reports only exceeded cells (so only those become observed at the merge)
 * and its indicator keeps the initial-majorant test, not
 * pnt_grid_cell_unobserved; every pass stays exact, coarse-to-fine infers
 * from the exceeded cells alone and tightening never triggers.
 * Errors: INVALID_ARGUMENT, MISMATCH (medium of another context),
 * OUT_OF_MEMORY, CORRUPT_DATA (kernel build failed: see the build log),
 * TOO_LARGE (the launch passed the context's deadline, or the context is
 * stuck: see pnt_cl_context_set_deadline; nothing is written), TOO_LARGE
 * (a ray passed the scalar trackers' work bound,
 * PNT_TRACKER_MAX_EXPECTED_STEPS in pnt_trackers.h, e.g. a zero direction
 * with t_max = +inf or a 1e30 majorant: it stops at the segment that
 * passes it, in bounded time, its estimate is 0; the other rays are
 * computed), OUT_OF_RANGE (the scalar tracker's rule: a ray's weight
 * overflowed to +-Inf or NaN, FIXED mode with densities far above the
 * majorant; its estimate is 0, the other rays are computed; never OK with
 * a non-finite estimate). With several, the first of INVALID_ARGUMENT (a
 * bad ray), TOO_LARGE, OUT_OF_RANGE is returned. */
pnt_status pnt_cl_estimate_transmittance(pnt_cl_recorder *rec,
                                         const pnt_cl_medium *medium,
                                         const pnt_cl_trace_desc *desc,
                                         const float *origins,
                                         const float *directions,
                                         const float *t_min, const float *t_max,
                                         size_t n, pnt_rng *rngs,
                                         float *estimates);


#ifdef __cplusplus
}
#endif

#endif /* PNT_OPENCL_H */
