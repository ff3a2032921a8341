// SPDX-License-Identifier: Apache-2.0
// render_simd.cpp — the wavefront fast path of pnt-render (see
// render_simd.h): one row of paths advanced bounce by bounce, the free
// flights and shadow rays of each bounce traced as one SIMD batch.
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

// Queues the ray of path k (render space o, d over [t0, t1]) in medium space.
static void queue_ray(SimdPath &sp, const Mat4 &mfr, Vec3 o, Vec3 d, float t0, float t1,
                      const pnt_rng &rng, uint32_t k) {
  const Vec3 om = mfr.point(o), dm = mfr.vector(d);
  sp.o.insert(sp.o.end(), {om.x, om.y, om.z});
  sp.d.insert(sp.d.end(), {dm.x, dm.y, dm.z});
  sp.t0.push_back(t0);
  sp.t1.push_back(t1);
  sp.rngs.push_back(rng);
  sp.index.push_back(k);
}

static void clear_queue(SimdPath &sp) {
  sp.o.clear();
  sp.d.clear();
  sp.t0.clear();
  sp.t1.clear();
  sp.rngs.clear();
  sp.index.clear();
}

static pnt_ray_batch queued_batch(const SimdPath &sp) {
  return {sp.o.data(), sp.d.data(), sp.t0.data(), sp.t1.data(), sp.index.size()};
}

// Boundary test and one batched free flight for every live path; a path
// that escapes gathers the environment and ends. Returns the paths queued.
size_t Renderer::simd_free_flights(SimdPath &sp, std::vector<PathState> &paths,
                                   std::vector<pnt_rng> &rngs) const {
  const Mat4 &mfr = medium_->medium_from_render();
  clear_queue(sp);
  for (uint32_t k = 0; k < paths.size(); ++k) {
    PathState &p = paths[k];
    if (!p.alive) continue;
    float t0, t1;
    if (!intersect_boundary(scene_.boundary, object_from_render_, p.o, p.d, &t0, &t1)) {
      p.L = p.L + p.beta * environment(p.d);
      p.alive = false;
      continue;
    }
    queue_ray(sp, mfr, p.o, p.d, t0, t1, rngs[k], k);
  }
  const size_t n = sp.index.size();
  if (n == 0) return 0;
  sp.hits.resize(n);
  sp.want_ray_paths(n);
  const pnt_ray_batch batch = queued_batch(sp);
  if (pnt_simd_object_sample_free_flight(sp.tracker, &sp.call, &batch, sp.rngs.data(),
                                         sp.hits.data()) ==
      PNT_ERROR_TOO_LARGE)
    ++sp.too_large;
  for (size_t q = 0; q < n; ++q) {
    PathState &p = paths[sp.index[q]];
    rngs[sp.index[q]] = sp.rngs[q];
    p.path += sp.ray_path[q];
    p.initial_path += sp.ray_initial[q];
    const pnt_collision &c = sp.hits[q];
    p.beta = p.beta * c.weight;
    if (!c.collided) {  // the boundary is convex: the ray leaves for good
      p.L = p.L + p.beta * environment(p.d);
      p.alive = false;
      continue;
    }
    p.beta = p.beta * medium_->albedo();
    if (p.depth++ >= max_depth_) {
      p.alive = false;
      continue;
    }
    p.x = p.o + p.d * c.t;
  }
  return n;
}

// Next-event estimation: per distant light, one batch of shadow rays from
// every live path's collision point (the order of the scalar trace).
void Renderer::simd_shadow_rays(SimdPath &sp, std::vector<PathState> &paths,
                                std::vector<pnt_rng> &rngs) const {
  const Mat4 &mfr = medium_->medium_from_render();
  for (const Light &l : scene_.lights) {
    if (l.type != LightType::Distant) continue;
    clear_queue(sp);
    for (uint32_t k = 0; k < paths.size(); ++k) {
      const PathState &p = paths[k];
      float s0, s1;
      if (p.alive &&
          intersect_boundary(scene_.boundary, object_from_render_, p.x, l.to_light, &s0, &s1))
        queue_ray(sp, mfr, p.x, l.to_light, s0, s1, rngs[k], k);
    }
    sp.T.assign(sp.index.size(), 1.0f);
    if (!sp.index.empty()) {
      sp.want_ray_paths(sp.index.size());
      const pnt_ray_batch batch = queued_batch(sp);
      if (pnt_simd_object_estimate_transmittance(sp.tracker, &sp.call, settings_.nee, &batch,
                                                 sp.rngs.data(), sp.T.data()) ==
          PNT_ERROR_TOO_LARGE)
        ++sp.too_large;
      for (size_t q = 0; q < sp.index.size(); ++q) {
        paths[sp.index[q]].path += sp.ray_path[q];
        paths[sp.index[q]].initial_path += sp.ray_initial[q];
      }
    }
    size_t q = 0;
    for (uint32_t k = 0; k < paths.size(); ++k) {
      PathState &p = paths[k];
      if (!p.alive) continue;
      float T = 1.0f;
      if (q < sp.index.size() && sp.index[q] == k) {
        T = sp.T[q];
        rngs[k] = sp.rngs[q];
        ++q;
      }
      if (T != 0.0f) p.L = p.L + p.beta * l.L * (hg_phase(dot(p.d, l.to_light), medium_->g()) * T);
    }
  }
}

// Phase sampling and Russian roulette, per path (scalar, as in trace()).
void Renderer::simd_scatter(std::vector<PathState> &paths, std::vector<pnt_rng> &rngs) const {
  for (uint32_t k = 0; k < paths.size(); ++k) {
    PathState &p = paths[k];
    if (!p.alive) continue;
    pnt_rng &rng = rngs[k];
    const float u1 = pnt_rng_next_float(&rng), u2 = pnt_rng_next_float(&rng);
    p.d = sample_hg(p.d, medium_->g(), u1, u2);
    p.o = p.x;
    if (p.depth >= 3) {
      const float q = std::max(std::fabs(p.beta.r), std::max(std::fabs(p.beta.g), std::fabs(p.beta.b)));
      if (q < 1.0f) {
        if (pnt_rng_next_float(&rng) >= q) {
          p.alive = false;
          continue;
        }
        p.beta = p.beta * (1.0f / q);
      }
    }
  }
}

// Rows [y0, y1): width x spp paths per row, traced together from the
// camera to the end (one batch per bounce for all of them).
void Renderer::render_rows_batch_simd(SimdPath &sp, int y0, int y1, pnt_tracker_counts *counts) {
  const int spp = settings_.spp;
  const size_t per_row = size_t(width_) * size_t(spp);
  const size_t n = per_row * size_t(y1 - y0);
  std::vector<PathState> paths(n);
  std::vector<pnt_rng> rngs(n);
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < width_; ++x) {
      const size_t i = size_t(y) * size_t(width_) + size_t(x);
      for (int s = 0; s < spp; ++s) {
        const size_t k = size_t(y - y0) * per_row + size_t(x) * size_t(spp) + size_t(s);
        pnt_rng_init(&rngs[k], settings_.seed, uint32_t(i), uint32_t(passes_), uint32_t(s));
        float jx = 0.5f, jy = 0.5f;
        if (settings_.jitter) {
          jx = pnt_rng_next_float(&rngs[k]);
          jy = pnt_rng_next_float(&rngs[k]);
        }
        camera_ray(x, y, jx, jy, &paths[k].o, &paths[k].d);
      }
    }
  const pnt_tracker_counts before = sp.call.counts;
  while (simd_free_flights(sp, paths, rngs) > 0) {
    simd_shadow_rays(sp, paths, rngs);
    simd_scatter(paths, rngs);
  }
  const uint64_t evals = sp.call.counts.evaluations - before.evaluations;
  const uint64_t exceeded = sp.call.counts.exceeded - before.exceeded;
  const uint64_t pixels = uint64_t(width_) * uint64_t(y1 - y0);
  for (uint64_t j = 0; j < pixels; ++j) {
    const size_t i = size_t(y0) * size_t(width_) + size_t(j);
    Rgb acc(0.0f);
    double path = 0, initial = 0;
    for (int s = 0; s < spp; ++s) {
      const PathState &ps = paths[size_t(j) * size_t(spp) + size_t(s)];
      path += ps.path;
      initial += ps.initial_path;
      Rgb L = ps.L;
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(L[c])) L[c] = 0.0f;  // never let one NaN poison the average
      acc = acc + L;
    }
    acc = acc * (1.0f / float(spp));
    for (int c = 0; c < 3; ++c) pass_rgb_[3 * i + size_t(c)] = acc[c];
    // Batched calls count per batch, not per pixel: the batch's count spread
    // evenly over its pixels (the remainder to the first ones), so the AOV
    // still sums to the pass's total.
    pass_evals_[i] = uint32_t(std::min<uint64_t>(evals / pixels + (j < evals % pixels), UINT32_MAX));
    pass_exceeded_[i] =
        uint32_t(std::min<uint64_t>(exceeded / pixels + (j < exceeded % pixels), UINT32_MAX));
    pass_initial_[i] = path > 0 ? float(initial / path) : 0.0f;
  }
  counts->evaluations += evals;
  counts->exceeded += exceeded;
  counts->invalid += sp.call.counts.invalid - before.invalid;
  counts->probes += sp.call.counts.probes - before.probes;
  counts->probe_exceeded += sp.call.counts.probe_exceeded - before.probe_exceeded;
  counts->segments += sp.call.counts.segments - before.segments;
  counts->calls += sp.call.counts.calls - before.calls;
  counts->path_length += sp.call.counts.path_length - before.path_length;
  counts->initial_path_length += sp.call.counts.initial_path_length - before.initial_path_length;
}

// About 2048 paths per batch: full vectors for most of each bounce (a
// batch's last rays run with idle lanes, so small batches waste lanes).
int Renderer::row_block() const {
  const int per_row = std::max(1, width_ * settings_.spp);
  return std::max(1, std::min(height_, 2048 / per_row));
}

void Renderer::render_rows_simd(SimdPath &sp, pnt_tracker_counts *counts,
                                std::atomic<int> &next_row, const std::atomic<bool> *cancel,
                                std::atomic<bool> &cancelled) {
  // Batches are whole blocks of rows_ (row_block(): one process and many
  // deal the same batches).
  const int chunk = row_block(), n = int(rows_.size());
  for (int k; (k = next_row.fetch_add(chunk)) < n;) {
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      cancelled = true;
      return;
    }
    render_rows_batch_simd(sp, rows_[size_t(k)], rows_[size_t(std::min(n, k + chunk) - 1)] + 1, counts);
  }
}

}  // namespace pntr
