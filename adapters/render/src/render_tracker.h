/* SPDX-License-Identifier: Apache-2.0 */
// render_tracker.h — the batch tracker under pnt-render's one bounce loop
// (render_bounce.cpp): a queue of rays in medium space, traced as one batch
// of free flights or of transmittance estimates. The SIMD tracker traces a
// batch across its lanes (render_simd.h); the scalar tracker is a batch of
// one (ScalarBatch). Each ray carries its own random stream, so a path's
// result does not depend on the batch it is traced in.
#ifndef PNT_RENDER_RENDER_TRACKER_H
#define PNT_RENDER_RENDER_TRACKER_H

#include "math.h"

#include <pnt/pnt_trackers.h>

#include <cstdint>
#include <vector>

namespace pntr {

// The rays of one batch (medium space) and what the tracker returns per ray.
struct RayQueue {
  std::vector<float> o, d, t0, t1;       // 3 floats per ray for o and d
  std::vector<pnt_rng> rngs;             // each ray's stream, written back
  std::vector<uint32_t> index;           // path of each queued ray
  std::vector<pnt_collision> hits;       // free flights
  std::vector<float> T;                  // transmittances
  // per ray: the majorant path walked and its part in cells still at the
  // initial majorant (the bias indicator)
  std::vector<double> ray_path, ray_initial;
  // the batches of free flights traced and their rays (the batch fill)
  uint64_t flight_batches = 0, flight_rays = 0;

  size_t size() const { return index.size(); }
  void clear() {
    o.clear(), d.clear(), t0.clear(), t1.clear(), rngs.clear(), index.clear();
  }
  void push(const float om[3], const float dm[3], float s0, float s1, const pnt_rng &rng,
            uint32_t k) {
    o.insert(o.end(), om, om + 3);
    d.insert(d.end(), dm, dm + 3);
    t0.push_back(s0), t1.push_back(s1), rngs.push_back(rng), index.push_back(k);
  }
  // Sizes the outputs for the queued rays.
  void size_outputs() {
    hits.resize(size()), T.assign(size(), 1.0f), ray_path.resize(size()),
        ray_initial.resize(size());
  }
};

// A tracker that traces a RayQueue. Not thread-safe: one per worker.
class BatchTracker {
 public:
  virtual ~BatchTracker() = default;
  // Free flights of every queued ray into q.hits (and q.ray_path/initial).
  virtual void free_flights(RayQueue &q) = 0;
  // Transmittance estimates of every queued ray into q.T.
  virtual void transmittances(RayQueue &q, pnt_transmittance_estimator nee) = 0;
  // The tracker's running counters (a pass sums them per worker).
  virtual const pnt_tracker_counts &counts() const = 0;
  // Paths traced together: 1 traces path after path.
  virtual size_t lanes() const = 0;
  uint64_t too_large = 0;  // calls that returned TOO_LARGE (the work bound)
};

// The scalar tracker (pnt_tracker.h) as a batch of one ray at a time.
class ScalarBatch final : public BatchTracker {
 public:
  ScalarBatch(pnt_tracker *tracker, pnt_free_flight_method free_flight)
      : tracker_(tracker), free_flight_(free_flight) {}
  void free_flights(RayQueue &q) override;
  void transmittances(RayQueue &q, pnt_transmittance_estimator nee) override;
  const pnt_tracker_counts &counts() const override { return tracker_->counts; }
  size_t lanes() const override { return 1; }

 private:
  pnt_tracker *tracker_;
  pnt_free_flight_method free_flight_;
};

// One path of the bounce loop.
struct PathState {
  Vec3 o, d, x;  // ray origin and direction; x: the last collision point
  Rgb beta{1.0f}, L{0.0f};
  int depth = 0;
  bool alive = true;
  // the bias indicator: majorant path walked by all its rays, and the part
  // in cells still at the initial majorant (the per-pixel AOV)
  double path = 0, initial_path = 0;
};

float hg_phase(float cos_theta, float g);
Vec3 sample_hg(Vec3 d, float g, float u1, float u2);

}  // namespace pntr

#endif
