/* SPDX-License-Identifier: Apache-2.0 */
// render_simd.h — pnt-render's fast path: the SIMD tracker (pnt_simd.h) as
// the batch tracker of the one bounce loop (render_bounce.cpp): every free
// flight and every shadow ray of a bounce of up to 512 paths in flight (a
// block of rows of about 8192 paths, refilled as paths end) in one batch.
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
#include "render_tracker.h"

#include <pnt/pnt_simd.h>

#include <memory>
#include <string>
#include <vector>

namespace pntr {

class Medium;
struct RenderSettings;

// One worker thread's SIMD tracker and wavefront buffers (never shared).
// The SIMD tracker as a batch tracker: each queued ray on a lane.
struct SimdPath final : BatchTracker {
  pnt_simd_tracker settings;          // what create() chose (a record: traced through `tracker`)
  pnt_simd_object *tracker = nullptr; // the committed tracker over `settings`
  pnt_simd_call call{};               // this worker's recorder, counts and per-ray outputs
  pnt_scalar_density scalar{};   // the per-lane fallback density
  const pnt_medium *medium = nullptr;

  SimdPath() = default;
  SimdPath(const SimdPath &) = delete;
  SimdPath &operator=(const SimdPath &) = delete;
  ~SimdPath() override { pnt_simd_object_destroy(tracker); }

  void free_flights(RayQueue &q) override;
  void transmittances(RayQueue &q, pnt_transmittance_estimator nee) override;
  const pnt_tracker_counts &counts() const override { return call.counts; }
  size_t lanes() const override { return pnt_simd_lanes(); }

  // Creates and commits the tracker object from `settings` (on its grid).
  pnt_status commit();

  // Points the tracker at a new grid and recorder (a resumed checkpoint):
  // a new committed object on that grid.
  pnt_status rebind(const pnt_grid *grid, pnt_recorder *recorder) {
    settings.grid = grid;
    if (call.recorder) call.recorder = recorder;
    return commit();
  }

  // A SIMD path for this worker, or nullptr with *why set when the
  // settings need the scalar path. `recorder` is the worker's.
  static std::unique_ptr<SimdPath> create(const RenderSettings &settings, const pnt_grid *grid,
                                          const Medium &medium, pnt_majorant_mode mode,
                                          pnt_recorder *recorder, std::string *why);

 private:
  pnt_ray_batch rays(RayQueue &q);
};


// "simd-AVX3" etc.: the backend name for the summary line.
std::string simd_backend_name();

}  // namespace pntr

#endif
