/* SPDX-License-Identifier: Apache-2.0 */
// render_simd.h — pnt-render's fast path: the path tracer of render.cpp run
// wavefront-style, a batch of image rows (about 2048 paths) at a time, with
// every free flight and every shadow ray of a bounce batched through pnt's
// SIMD tracker (pnt_simd.h).
//
// The same random streams are consumed in the same order as the scalar
// path (camera jitter, free flight, one shadow ray per distant light, phase
// sampling, roulette), and the SIMD tracker draws exactly the scalar
// tracker's numbers, so the image agrees with the scalar path pixel by
// pixel except where float rounding of a segment end or of log/exp flips a
// decision (then the pixel differs by one sample's worth of noise; the
// tests compare tiles within 3 standard errors). Paths are independent, so
// the image is still bit-identical for any thread count. The per-pixel
// evaluation AOV is the batch's count spread evenly over its pixels; the
// bias indicator (walked majorant path, its part at the initial majorant)
// comes per ray from the SIMD tracker, so its AOV is per pixel as on the
// scalar path.
//
// The density: a pnt_medium (cloud, analytic media) is evaluated by pnt's
// vectorised medium packet times the extinction scale; a NanoVDB medium by
// the SIMD tracker's own NanoVDB sampling (one ReadAccessor per lane) times
// the scale; any other medium (uniform grid, homogeneous) goes through the
// renderer's scalar extinction per lane (traversal and estimators stay
// vectorised).
// Not covered (the renderer keeps the scalar path, and says so): weighted
// delta tracking with fixed (unclamped) majorants, where it differs from
// delta tracking (the SIMD tracker has delta tracking only).
#ifndef PNT_RENDER_RENDER_SIMD_H
#define PNT_RENDER_RENDER_SIMD_H

#include "math.h"

#include <pnt/pnt_simd.h>

#include <memory>
#include <string>
#include <vector>

namespace pntr {

class Medium;
struct RenderSettings;

// One worker thread's SIMD tracker and wavefront buffers (never shared).
struct SimdPath {
  pnt_simd_tracker settings;     // what create() chose (a record: traced through `tracker`)
  pnt_simd_object *tracker = nullptr; // the committed tracker over `settings`
  pnt_simd_call call{};          // this worker's recorder, counts and per-ray outputs
  pnt_scalar_density scalar{};   // the per-lane fallback density
  const pnt_medium *medium = nullptr;
  // Wavefront buffers, reused from row to row.
  std::vector<float> o, d, t0, t1;
  std::vector<pnt_rng> rngs;
  std::vector<pnt_collision> hits;
  std::vector<float> T;
  std::vector<uint32_t> index; // path of each queued ray
  std::vector<double> ray_path, ray_initial; // per queued ray: the indicator
  uint64_t too_large = 0;        // batches that returned TOO_LARGE (render.cpp)

  SimdPath() = default;
  SimdPath(const SimdPath &) = delete;
  SimdPath &operator=(const SimdPath &) = delete;
  ~SimdPath() { pnt_simd_object_destroy(tracker); }

  // Points the tracker's per-ray indicator outputs at n entries.
  void want_ray_paths(size_t n) {
    ray_path.resize(n);
    ray_initial.resize(n);
    call.ray_path_lengths = ray_path.data();
    call.ray_initial_path_lengths = ray_initial.data();
  }

  // Creates and commits the tracker object from `settings` (on its grid).
  pnt_status commit();

  // A SIMD path for this worker, or nullptr with *why set when the
  // settings need the scalar path. `recorder` is the worker's.
  // Points the tracker at a new grid and recorder (a resumed checkpoint):
  // a new committed object on that grid.
  pnt_status rebind(const pnt_grid *grid, pnt_recorder *recorder) {
    settings.grid = grid;
    if (call.recorder) call.recorder = recorder;
    return commit();
  }

  static std::unique_ptr<SimdPath> create(const RenderSettings &settings, const pnt_grid *grid,
                                          const Medium &medium, pnt_majorant_mode mode,
                                          pnt_recorder *recorder, std::string *why);
};

// One path of a wavefront row: its ray, collision point, throughput,
// radiance (its random stream lives beside it, in an array for the batch).
struct PathState {
  Vec3 o, d, x;  // ray origin and direction; x: the last collision point
  Rgb beta{1.0f}, L{0.0f};
  int depth = 0;
  bool alive = true;
  // the bias indicator: majorant path walked by all its rays, and the part
  // in cells still at the initial majorant (the per-pixel AOV)
  double path = 0, initial_path = 0;
};

// The scattering helpers of the scalar trace (render.cpp), shared.
float hg_phase(float cos_theta, float g);
Vec3 sample_hg(Vec3 d, float g, float u1, float u2);

// "simd-AVX3" etc.: the backend name for the summary line.
std::string simd_backend_name();

}  // namespace pntr

#endif
