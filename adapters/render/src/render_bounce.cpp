// SPDX-License-Identifier: Apache-2.0
// render_bounce.cpp — pnt-render's one path tracer: a block of paths from
// the camera, advanced bounce by bounce over a batch tracker
// (render_tracker.h): escape and environment, free flight, next-event
// estimation, Henyey-Greenstein sampling and Russian roulette, each written
// once for every tracker. Per path the random numbers are drawn in one
// order (jitter; per bounce: free flight, one transmittance per distant
// light, the phase sample, the roulette), so a path's radiance does not
// depend on the tracker's batch size.
#include "render.h"
#include "render_tracker.h"
#include "render_worker.h"
#include "row_pool.h"

#include <algorithm>
#include <cmath>

namespace pntr {

// One scalar call per ray of the queue, with the majorant path (and its
// initial-cell part) that call walked kept per ray for the bias AOV.
template <class Trace>
static size_t trace_each(const pnt_tracker *tracker, RayQueue &q, Trace trace) {
  size_t too_large = 0;
  for (size_t k = 0; k < q.size(); ++k) {
    const double p0 = tracker->counts.path_length, i0 = tracker->counts.initial_path_length;
    if (trace(k) == PNT_ERROR_TOO_LARGE) ++too_large;
    q.ray_path[k] = tracker->counts.path_length - p0;
    q.ray_initial[k] = tracker->counts.initial_path_length - i0;
  }
  return too_large;
}

void ScalarBatch::free_flights(RayQueue &q) {
  too_large += trace_each(tracker_, q, [&](size_t k) {
    return pnt_sample_free_flight(tracker_, free_flight_, &q.o[3 * k], &q.d[3 * k], q.t0[k],
                                  q.t1[k], &q.rngs[k], &q.hits[k]);
  });
}

void ScalarBatch::transmittances(RayQueue &q, pnt_transmittance_estimator nee) {
  too_large += trace_each(tracker_, q, [&](size_t k) {
    return pnt_estimate_transmittance(tracker_, nee, &q.o[3 * k], &q.d[3 * k], q.t0[k], q.t1[k],
                                      &q.rngs[k], &q.T[k]);
  });
}

Rgb Renderer::environment(Vec3 d) const {
  Rgb sum(0.0f);
  for (const Light &l : scene_.lights) {
    if (l.type != LightType::Infinite) continue;
    if (!l.sky) { sum = sum + l.L; continue; }
    float c = dot(d, l.up);
    Rgb col;
    if (c >= 0) {
      float t = std::sqrt(c);
      col = l.horizon * (1 - t) + l.zenith * t;
    } else {
      float t = std::min(1.0f, std::sqrt(-c) * 3.0f);
      col = l.horizon * (1 - t) + l.ground * t;
    }
    sum = sum + col * l.L;
  }
  return sum;
}

float hg_phase(float cos_theta, float g) {
  float denom = 1 + g * g - 2 * g * cos_theta;
  return (1 - g * g) / (4.0f * 3.14159265f * denom * std::sqrt(std::max(denom, 1e-12f)));
}

// Samples a direction from Henyey-Greenstein around the propagation
// direction d (cos = dot(d, d_new)); phase / pdf = 1.
Vec3 sample_hg(Vec3 d, float g, float u1, float u2) {
  float cos_t;
  if (std::fabs(g) < 1e-3f) {
    cos_t = 1 - 2 * u1;
  } else {
    float s = (1 - g * g) / (1 - g + 2 * g * u1);
    cos_t = (1 + g * g - s * s) / (2 * g);
  }
  cos_t = std::min(1.0f, std::max(-1.0f, cos_t));
  float sin_t = std::sqrt(std::max(0.0f, 1 - cos_t * cos_t));
  float phi = 2 * 3.14159265f * u2;
  Vec3 a = std::fabs(d.x) > 0.9f ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
  Vec3 t1 = normalize(cross(a, d)), t2 = cross(d, t1);
  return normalize(t1 * (sin_t * std::cos(phi)) + t2 * (sin_t * std::sin(phi)) + d * cos_t);
}

// Queues the ray of path k (render space o, d over [s0, s1]) in medium space.
void Renderer::queue_ray(RayQueue &q, Vec3 o, Vec3 d, float s0, float s1, const pnt_rng &rng,
                         uint32_t k) const {
  const Mat4 &mfr = medium_->medium_from_render();
  const Vec3 om = mfr.point(o), dm = mfr.vector(d);
  const float fo[3] = {om.x, om.y, om.z}, fd[3] = {dm.x, dm.y, dm.z};
  q.push(fo, fd, s0, s1, rng, k);
}

// Boundary test and one batch of free flights for every live path; a path
// that escapes gathers the environment and ends. Returns the paths queued.
size_t Renderer::free_flights(BatchTracker &bt, RayQueue &q, PathState *paths, pnt_rng *rngs,
                              size_t n) const {
  q.clear();
  for (uint32_t k = 0; k < n; ++k) {
    PathState &p = paths[k];
    if (!p.alive) continue;
    float t0, t1;
    if (!intersect_boundary(scene_.boundary, object_from_render_, p.o, p.d, &t0, &t1)) {
      p.L = p.L + p.beta * environment(p.d);
      p.alive = false;
      continue;
    }
    queue_ray(q, p.o, p.d, t0, t1, rngs[k], k);
  }
  if (q.size() == 0) return 0;
  q.size_outputs();
  ++q.flight_batches, q.flight_rays += q.size();
  bt.free_flights(q);
  for (size_t j = 0; j < q.size(); ++j) {
    PathState &p = paths[q.index[j]];
    rngs[q.index[j]] = q.rngs[j];
    p.path += q.ray_path[j];
    p.initial_path += q.ray_initial[j];
    const pnt_collision &c = q.hits[j];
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
  return q.size();
}

// Next-event estimation towards each distant light (a delta light, so no
// MIS; the environment is reached by phase sampling only): per light, one
// batch of shadow rays from every live path's collision point.
void Renderer::shadow_rays(BatchTracker &bt, RayQueue &q, PathState *paths, pnt_rng *rngs,
                           size_t n) const {
  for (const Light &l : scene_.lights) {
    if (l.type != LightType::Distant) continue;
    q.clear();
    for (uint32_t k = 0; k < n; ++k) {
      const PathState &p = paths[k];
      float s0, s1;
      if (p.alive &&
          intersect_boundary(scene_.boundary, object_from_render_, p.x, l.to_light, &s0, &s1))
        queue_ray(q, p.x, l.to_light, s0, s1, rngs[k], k);
    }
    q.size_outputs();
    if (q.size()) {
      bt.transmittances(q, settings_.nee);
      for (size_t j = 0; j < q.size(); ++j) {
        paths[q.index[j]].path += q.ray_path[j];
        paths[q.index[j]].initial_path += q.ray_initial[j];
      }
    }
    size_t j = 0;
    for (uint32_t k = 0; k < n; ++k) {
      PathState &p = paths[k];
      if (!p.alive) continue;
      float T = 1.0f;
      if (j < q.size() && q.index[j] == k) {
        T = q.T[j];
        rngs[k] = q.rngs[j];
        ++j;
      }
      if (T != 0.0f) p.L = p.L + p.beta * l.L * (hg_phase(dot(p.d, l.to_light), medium_->g()) * T);
    }
  }
}

// Phase sampling and Russian roulette on the throughput, per path.
void Renderer::scatter(PathState *paths, pnt_rng *rngs, size_t n) const {
  for (uint32_t k = 0; k < n; ++k) {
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

// The bounce loop: n paths traced together to their end.
void Renderer::trace_paths(BatchTracker &bt, RayQueue &q, PathState *paths, pnt_rng *rngs,
                           size_t n) const {
  while (free_flights(bt, q, paths, rngs, n) > 0) {
    shadow_rays(bt, q, paths, rngs, n);
    scatter(paths, rngs, n);
  }
}

// Whether path p's ray enters the medium's box; if not, the path ends with
// the environment (free_flights' escape, the same operations).
bool Renderer::enters_box(PathState &p) const {
  float t0, t1;
  if (intersect_boundary(scene_.boundary, object_from_render_, p.o, p.d, &t0, &t1)) return true;
  p.L = p.L + p.beta * environment(p.d);
  p.alive = false;
  return false;
}

// Lane refill: the block's n paths through at most kBatchSlots slots; a
// slot whose path has ended takes the block's next path before the next
// bounce, so every batch stays full until the block runs out (without it,
// each bounce's batch shrinks as paths end). Paths keep their own streams:
// the radiance of each is what it would be alone.
void Renderer::trace_refilled(Worker &w, BatchTracker &bt, PathState *paths, pnt_rng *rngs,
                              size_t n) const {
  const size_t slots = std::min(n, kBatchSlots), none = SIZE_MAX;
  std::vector<PathState> &sp = w.slot_paths;
  std::vector<pnt_rng> &sr = w.slot_rngs;
  std::vector<size_t> &owner = w.slot_owner;
  sp.assign(paths, paths + slots);
  sr.assign(rngs, rngs + slots);
  owner.resize(slots);
  for (size_t k = 0; k < slots; ++k) owner[k] = k;
  size_t next = slots, live = slots;
  while (live > 0) {
    if (free_flights(bt, w.queue, sp.data(), sr.data(), slots) > 0) {
      shadow_rays(bt, w.queue, sp.data(), sr.data(), slots);
      scatter(sp.data(), sr.data(), slots);
    }
    for (size_t k = 0; k < slots; ++k) {
      if (sp[k].alive || owner[k] == none) continue;
      paths[owner[k]] = sp[k];
      // the next path that enters the medium's box (one that misses it
      // ends here, as free_flights would end it: the environment)
      while (next < n && !enters_box(paths[next])) ++next;
      if (next < n) {
        sp[k] = paths[next], sr[k] = rngs[next], owner[k] = next++;
      } else {
        owner[k] = none, --live;
      }
    }
  }
}

// Rows [y0, y1): width x spp paths, each with its stream (seed, pixel,
// pass, sample) and jittered camera ray, traced through bt and averaged
// per pixel. A batch of one traces the pixels' paths one after another and
// counts each pixel's evaluations exactly; a wider batch traces them all
// together and spreads the block's count evenly over its pixels (the
// remainder to the first ones), so the AOV still sums to the pass's total.
void Renderer::render_block(Worker &w, BatchTracker &bt, int y0, int y1) {
  const int spp = settings_.spp;
  const size_t per_row = size_t(width_) * size_t(spp);
  const size_t n = per_row * size_t(y1 - y0);
  std::vector<PathState> &paths = w.paths;
  std::vector<pnt_rng> &rngs = w.rngs;
  paths.assign(n, PathState());
  rngs.resize(n);
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < width_; ++x) {
      const size_t i = size_t(y) * size_t(width_) + size_t(x);
      for (int s = 0; s < spp; ++s) {
        const size_t k = size_t(y - y0) * per_row + size_t(x) * size_t(spp) + size_t(s);
        pnt_rng_init(&rngs[k], settings_.seed, uint32_t(i), uint32_t(passes_), uint32_t(s));
        jittered_camera_ray(x, y, rngs[k], &paths[k].o, &paths[k].d);
      }
    }
  const pnt_tracker_counts before = bt.counts();
  const uint64_t pixels = uint64_t(width_) * uint64_t(y1 - y0);
  const bool one = bt.lanes() == 1;
  if (!one) trace_refilled(w, bt, paths.data(), rngs.data(), n);
  const uint64_t evals = bt.counts().evaluations - before.evaluations;
  const uint64_t exceeded = bt.counts().exceeded - before.exceeded;
  for (uint64_t j = 0; j < pixels; ++j) {
    const size_t i = size_t(y0) * size_t(width_) + size_t(j);
    const pnt_tracker_counts c0 = bt.counts();
    PathState *ps = &paths[size_t(j) * size_t(spp)];
    pnt_rng *pr = &rngs[size_t(j) * size_t(spp)];
    if (one)
      for (int s = 0; s < spp; ++s) trace_paths(bt, w.queue, ps + s, pr + s, 1);
    Rgb acc(0.0f);
    double path = 0, initial = 0;
    for (int s = 0; s < spp; ++s) {
      path += ps[s].path;
      initial += ps[s].initial_path;
      Rgb L = ps[s].L;
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(L[c])) L[c] = 0.0f;  // never let one NaN poison the average
      acc = acc + L;
    }
    acc = acc * (1.0f / float(spp));
    for (int c = 0; c < 3; ++c) pass_rgb_[3 * i + size_t(c)] = acc[c];
    const pnt_tracker_counts &c1 = bt.counts();
    if (one) {  // the pixel's own counts (its running totals)
      pass_evals_[i] = uint32_t(std::min<uint64_t>(c1.evaluations - c0.evaluations, UINT32_MAX));
      pass_exceeded_[i] = uint32_t(std::min<uint64_t>(c1.exceeded - c0.exceeded, UINT32_MAX));
      path = c1.path_length - c0.path_length;
      initial = c1.initial_path_length - c0.initial_path_length;
    } else {
      pass_evals_[i] = uint32_t(std::min<uint64_t>(evals / pixels + (j < evals % pixels), UINT32_MAX));
      pass_exceeded_[i] =
          uint32_t(std::min<uint64_t>(exceeded / pixels + (j < exceeded % pixels), UINT32_MAX));
    }
    pass_initial_[i] = path > 0 ? float(initial / path) : 0.0f;
  }
  if (&bt.counts() == &w.tracker.counts) return;
  // a tracker of its own (SIMD): its counts join the worker's, which the pass sums
  const pnt_tracker_counts &a = bt.counts();
  pnt_tracker_counts &c = w.tracker.counts;
  c.evaluations += a.evaluations - before.evaluations;
  c.exceeded += a.exceeded - before.exceeded;
  c.invalid += a.invalid - before.invalid;
  c.probes += a.probes - before.probes;
  c.probe_exceeded += a.probe_exceeded - before.probe_exceeded;
  c.segments += a.segments - before.segments;
  c.calls += a.calls - before.calls;
  c.path_length += a.path_length - before.path_length;
  c.initial_path_length += a.initial_path_length - before.initial_path_length;
}

void Renderer::batch_fill(uint64_t *batches, uint64_t *rays, uint64_t *lanes) const {
  *batches = *rays = 0;
  *lanes = 1;
  for (const auto &w : workers_) {
    *batches += w->queue.flight_batches, *rays += w->queue.flight_rays;
    *lanes = w->simd ? w->simd->lanes() : 1;
  }
}

// Blocks of rows_ to this worker until none is left or the run is
// cancelled: single rows for a batch of one, row_block() rows for a wider
// batch (one process and many deal the same batches).
void Renderer::render_rows(Worker &w, std::atomic<int> &next_row, const std::atomic<bool> *cancel,
                           std::atomic<bool> &cancelled) {
  BatchTracker &bt = w.batch();
  const int chunk = bt.lanes() == 1 ? 1 : row_block(), n = int(rows_.size());
  for (int k; (k = next_row.fetch_add(chunk)) < n;) {
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      cancelled = true;
      return;
    }
    render_block(w, bt, rows_[size_t(k)], rows_[size_t(std::min(n, k + chunk) - 1)] + 1);
  }
}

}  // namespace pntr
