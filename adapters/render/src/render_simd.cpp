// SPDX-License-Identifier: Apache-2.0
// render_simd.cpp — the SIMD tracker as pnt-render's batch tracker (see
// render_simd.h): the free flights and shadow rays of a bounce of a block
// of paths traced as one SIMD batch (the bounce loop: render_bounce.cpp).
#include "render_simd.h"

#include "render.h"

#include <algorithm>
#include <cmath>

namespace pntr {

namespace {

// extinction = scale x (pnt's vectorised pnt_medium density).
void scaled_medium_density(const pnt_density_packet *packet) {
  const SimdPath &path = *static_cast<const SimdPath *>(packet->user);
  pnt_density_packet inner = *packet;
  inner.user = const_cast<pnt_medium *>(path.medium);
  pnt_simd_medium_density(&inner);
  for (unsigned i = 0; i < packet->width; ++i)
    if (packet->valid[i]) packet->density[i] = path.scale * packet->density[i];
}

}  // namespace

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
  pnt_simd_tracker_init(&p->tracker, grid, nullptr);
  p->tracker.mode = mode;
  p->tracker.recorder = mode == PNT_MAJORANT_PROGRESSIVE ? recorder : nullptr;
  p->tracker.walk_on = settings.walk_on ? 1 : 0;
  if (mode == PNT_MAJORANT_PROGRESSIVE) {
    p->tracker.probe_rate = settings.probe_rate;
    p->tracker.probe_decay = settings.probe_decay;
  }
  float scale = 1.0f;
  p->medium = medium.vector_medium(&scale);
  const void *nano = p->medium ? nullptr : medium.nanovdb_grid(&scale);
  if (nano && pnt_simd_has_nanovdb()) {
    p->tracker.nanovdb_grid = nano;  // vectorised lerps, one accessor per lane
    p->tracker.density_scale = scale;
  } else if (p->medium) {
    p->scale = scale;
    p->tracker.density = pnt_simd_medium_packet(p->medium);
    p->tracker.density.evaluate = scaled_medium_density;
    p->tracker.density.user = p.get();
  } else {
    p->scalar.density = &Medium::extinction_fn;
    p->scalar.user = const_cast<Medium *>(&medium);
    p->tracker.density = {pnt_simd_scalar_density, &p->scalar, 1};
  }
  return p;
}

void SimdPath::free_flights(RayQueue &q) {
  const pnt_ray_batch batch = rays(q);
  if (pnt_simd_sample_free_flight(&tracker, &batch, q.rngs.data(), q.hits.data()) ==
      PNT_ERROR_TOO_LARGE)
    ++too_large;
}

void SimdPath::transmittances(RayQueue &q, pnt_transmittance_estimator nee) {
  const pnt_ray_batch batch = rays(q);
  if (pnt_simd_estimate_transmittance(&tracker, nee, &batch, q.rngs.data(), q.T.data()) ==
      PNT_ERROR_TOO_LARGE)
    ++too_large;
}

// The queue as the SIMD tracker's batch, its per-ray indicator outputs
// pointed at the queue's.
pnt_ray_batch SimdPath::rays(RayQueue &q) {
  tracker.ray_path_lengths = q.ray_path.data();
  tracker.ray_initial_path_lengths = q.ray_initial.data();
  return {q.o.data(), q.d.data(), q.t0.data(), q.t1.data(), q.size()};
}

// About kBlockPaths paths per block: with lane refill the batch stays
// full until the block's last paths, so the block only bounds the tail of
// shrinking batches (and the evaluation AOV's spread, render_bounce.cpp).
int Renderer::row_block() const {
  const int per_row = std::max(1, width_ * settings_.spp);
  return std::max(1, std::min(height_, int(kBlockPaths) / per_row));
}

}  // namespace pntr
