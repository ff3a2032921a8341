// SPDX-License-Identifier: Apache-2.0
// render_simd.cpp — the SIMD tracker as pnt-render's batch tracker (see
// render_simd.h): the free flights and shadow rays of a bounce of a block
// of paths traced as one SIMD batch (the bounce loop: render_bounce.cpp).
#include "render_simd.h"

#include "render.h"

#include <algorithm>
#include <cmath>

namespace pntr {

std::string simd_backend_name() { return std::string("simd-") + pnt_simd_chosen_target(); }

std::unique_ptr<SimdPath> SimdPath::create(const RenderSettings &settings, const pnt_grid *grid,
                                           const Medium &medium, pnt_majorant_mode mode,
                                           pnt_recorder *recorder, std::string *why) {
  // Weighted delta differs from delta only where a density exceeds its
  // majorant unclamped (FIXED mode); with clamping (progressive) the two are
  // the same algorithm, draw for draw.
  if (settings.free_flight != PNT_FREE_FLIGHT_DELTA && mode == PNT_MAJORANT_FIXED) {
    *why = "weighted-delta free flights with fixed majorants run on the scalar tracker (the "
           "SIMD tracker has delta tracking only)";
    return nullptr;
  }
  std::unique_ptr<SimdPath> p(new SimdPath);
  pnt_simd_tracker_init(&p->settings, grid, nullptr);
  p->settings.mode = mode;
  p->call.recorder = mode == PNT_MAJORANT_PROGRESSIVE ? recorder : nullptr;
  p->settings.walk_on = settings.walk_on ? 1 : 0;
  if (mode == PNT_MAJORANT_PROGRESSIVE) {
    p->settings.probe_rate = settings.probe_rate;
    p->settings.probe_decay = settings.probe_decay;
  }
  float scale = 1.0f;
  p->medium = medium.vector_medium(&scale);
  const void *nano = p->medium ? nullptr : medium.nanovdb_grid(&scale);
  if (nano && pnt_simd_has_nanovdb()) {
    p->settings.nanovdb_grid = nano;  // vectorised lerps, one accessor per lane
    p->settings.density_scale = scale;
  } else if (p->medium) {
    p->settings.medium = p->medium;   // pnt's vectorised medium packet x the scale
    p->settings.density_scale = scale;
  } else {
    p->scalar.density = &Medium::extinction_fn;
    p->scalar.user = const_cast<Medium *>(&medium);
    p->settings.density = {pnt_simd_scalar_density, &p->scalar, 1};
  }
  if (p->commit() != PNT_OK) {
    *why = std::string("the SIMD tracker refused the medium: ") + pnt_last_error_message();
    return nullptr;
  }
  return p;
}

pnt_status SimdPath::commit() {
  pnt_simd_object_destroy(tracker);
  tracker = nullptr;
  pnt_simd_object *obj = nullptr;
  pnt_status st = pnt_simd_object_create(settings.grid, &obj);
  if (st == PNT_OK && settings.density.evaluate)
    st = pnt_simd_object_set_density(obj, settings.density);
  else if (st == PNT_OK && settings.nanovdb_grid)
    st = pnt_simd_object_set_nanovdb(obj, settings.nanovdb_grid);
  else if (st == PNT_OK)
    st = pnt_simd_object_set_medium(obj, settings.medium);
  if (st == PNT_OK) st = pnt_simd_object_set_density_scale(obj, settings.density_scale);
  if (st == PNT_OK) st = pnt_simd_object_set_mode(obj, settings.mode);
  if (st == PNT_OK) st = pnt_simd_object_set_walk_on(obj, settings.walk_on);
  if (st == PNT_OK) st = pnt_simd_object_set_probes(obj, settings.probe_rate, settings.probe_decay);
  if (st == PNT_OK) st = pnt_simd_object_commit(obj);
  if (st != PNT_OK) {
    pnt_simd_object_destroy(obj);
    return st;
  }
  tracker = obj;
  return PNT_OK;
}

void SimdPath::free_flights(RayQueue &q) {
  const pnt_ray_batch batch = rays(q);
  if (pnt_simd_object_sample_free_flight(tracker, &call, &batch, q.rngs.data(), q.hits.data()) ==
      PNT_ERROR_TOO_LARGE)
    ++too_large;
}

void SimdPath::transmittances(RayQueue &q, pnt_transmittance_estimator nee) {
  const pnt_ray_batch batch = rays(q);
  if (pnt_simd_object_estimate_transmittance(tracker, &call, nee, &batch, q.rngs.data(),
                                             q.T.data()) == PNT_ERROR_TOO_LARGE)
    ++too_large;
}

// The queue as the SIMD tracker's batch, its per-ray indicator outputs
// pointed at the queue's.
pnt_ray_batch SimdPath::rays(RayQueue &q) {
  call.ray_path_lengths = q.ray_path.data();
  call.ray_initial_path_lengths = q.ray_initial.data();
  return {q.o.data(), q.d.data(), q.t0.data(), q.t1.data(), q.size()};
}

// About kBlockPaths paths per block: with lane refill the batch stays
// full until the block's last paths, so the block only bounds the tail of
// shrinking batches (and the evaluation AOV's spread, render_bounce.cpp).
// At most an eighth of the image's rows, so that a small image still gives
// every thread blocks (a 64x64 image was one block: one busy thread). It
// depends on the image alone, never on threads or ranks, so the blocks (and
// every statistic summed per block) are the same however they are dealt.
int Renderer::row_block() const {
  const int per_row = std::max(1, width_ * settings_.spp);
  const int eighth = (height_ + 7) / 8;
  return std::max(1, std::min(eighth, int(kBlockPaths) / per_row));
}

}  // namespace pntr
