/* SPDX-License-Identifier: Apache-2.0 */
// Private to the SIMD adapter: one tracker call as plain data, handed to
// the per-target kernel chosen by Highway's dynamic dispatch.
#ifndef PNT_SIMD_INTERNAL_H
#define PNT_SIMD_INTERNAL_H

#include <cstddef>
#include <cstdint>

#include "pnt/pnt_simd.h"

namespace pnt_simd {

// What the kernels need of the grid, read once per call.
struct GridView {
  float box_min[3], box_max[3];
  int32_t res[3];
  const float *majorants;
  // The learned control (pnt_grid_enable_control): per-cell control and
  // floor, both NULL on a grid without one.
  const float *controls;
  const float *floors;
  uint32_t cell_count;
  const float *faces[3]; // res[a] + 1 face positions per axis (float)
  const float *all_faces; // the three tables back to back
  int32_t face_offset[3]; // where each axis' table starts in all_faces
};

enum Task { kTransmittance = 0, kFreeFlight = 1 };

struct Job {
  Task task;
  pnt_transmittance_estimator estimator;
  pnt_majorant_mode mode;
  int walk_on;
  float adaptive_floor;
  pnt_recorder *recorder; // PROGRESSIVE only
  // The one density source: the renderer's packet density, or
  // pnt_simd_medium_density for a pnt_medium. Unset (evaluate NULL) when
  // nanovdb is set: the kernel then builds the NanoVDB packet density,
  // which needs one ReadAccessor per lane.
  pnt_packet_density density;
  const void *nanovdb;       // a nanovdb::NanoGrid<float>, or NULL
  float density_scale;     // every density x this (1: untouched)
  float probe_probability; // PROGRESSIVE probes: 0 = off
  float initial_majorant;  // the grid's m0 (segments still at it are probed)
  const uint8_t *cell_flags; // pnt_grid_cell_flags: unobserved cells, or NULL
  int observe;             // PROGRESSIVE on a learning grid: report evaluations
  // PROGRESSIVE on a grid with a control: every valid evaluation also goes
  // to pnt_recorder_record_control (as pnt_clamp / pnt_clamp_residual do).
  int control_stats;
  // RESIDUAL_RATIO on a grid with a control: the learned control and floor
  // replace m/2 (the scalar tracker's rule with tracker->control NULL).
  int learned_control;
  GridView grid;
  const pnt_ray_batch *rays;
  pnt_rng *rngs;
  float *estimates;     // kTransmittance
  pnt_collision *collisions; // kFreeFlight
  const uint8_t *valid; // per ray: 1 = trace it
  double *ray_path;         // per-ray indicator outputs, or NULL
  double *ray_initial_path;
  pnt_tracker_counts counts; // filled by the kernel
  int over_budget;           // 1: a ray passed the work bound (TOO_LARGE)
};

// Scalar set-up of one ray (the same double-precision clip and entry cell as
// pnt's own DDA). Returns 0 if the ray yields no segment.
struct RayStart {
  float t0, t1;
  int32_t cell[3];
  float next_t[3];
  float inv_dir[3];
  int32_t step[3];
};
int StartRay(const GridView &g, const float o[3], const float d[3], float t_min,
             float t_max, RayStart *out);

void RunJob(Job *job);       // dispatches
void MediumDensity(const pnt_density_packet *packet); // dispatches
unsigned ChosenLanes();

} // namespace pnt_simd

#endif
