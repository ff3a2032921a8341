/* SPDX-License-Identifier: Apache-2.0 */
// Shared helpers of the tracker tests: grids, the standard media, fixed test
// rays with reference transmittances, and running statistics.
#pragma once
#include <pnt/pnt.h>
#include <pnt/pnt_media.h>
#include <pnt/pnt_trackers.h>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

struct GridDel {
  void operator()(pnt_grid *g) const { pnt_grid_destroy(g); }
};
struct RecDel {
  void operator()(pnt_recorder *r) const { pnt_recorder_destroy(r); }
};
using Grid = std::unique_ptr<pnt_grid, GridDel>;
using Recorder = std::unique_ptr<pnt_recorder, RecDel>;

// A grid over the unit box with res^3 cells, every cell at `initial`.
inline Grid unit_grid(uint32_t res, float initial, float delta = 0.2f) {
  pnt_grid_desc d;
  pnt_grid_desc_init_box(&d, nullptr, nullptr, res);
  d.initial_majorant = initial;
  d.delta_absolute = delta;
  pnt_grid *g = nullptr;
  if (pnt_grid_create(&d, &g) != PNT_OK) return Grid();
  return Grid(g);
}

inline Recorder recorder_of(const pnt_grid *g) {
  pnt_recorder *r = nullptr;
  if (pnt_recorder_create(g, &r) != PNT_OK) return Recorder();
  return Recorder(r);
}

// One standard medium with its own voxel storage.
struct Medium {
  pnt_medium m{};
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  explicit Medium(uint32_t index) { pnt_medium_standard(index, &m, voxels.data()); }
  Medium(const Medium &) = delete;
  Medium &operator=(const Medium &) = delete;
};

// SplitMix64 for test inputs (rays), independent of pnt_rng.
struct InputRng {
  uint64_t s;
  explicit InputRng(uint64_t seed) : s(seed) {}
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

// A ray from p0 to p1 (t in [0, 1]), with its exact optical depth.
struct TestRay {
  float o[3], d[3];
  float t0 = 0.0f, t1 = 1.0f;
  double tau = 0.0;
  double T() const { return std::exp(-tau); }
};

// A chord between two random points of [-0.1, 1.1]^3 (t in [0, 1]; most
// cross the box), drawn per axis as (origin, end).
inline void random_chord(InputRng &rng, float o[3], float d[3]) {
  for (int k = 0; k < 3; ++k) {
    o[k] = float(-0.1 + 1.2 * rng.uniform());
    d[k] = float(-0.1 + 1.2 * rng.uniform()) - o[k];
  }
}

// n random chords (random_chord) with their exact optical depths.
inline std::vector<TestRay> make_rays(const pnt_medium &m, int n, uint64_t seed) {
  InputRng rng(seed);
  std::vector<TestRay> rays(n);
  for (auto &r : rays) {
    random_chord(rng, r.o, r.d);
    pnt_medium_optical_depth(&m, r.o, r.d, r.t0, r.t1, &r.tau, nullptr);
  }
  return rays;
}

// n rays for hard medium `hard` (pnt_medium_hard): the even ones between
// random points of [-0.1, 1.1]^3, the odd ones aimed through one of its
// features (reached at t = 0.5), with their exact optical depths.
inline std::vector<TestRay> hard_rays(const pnt_medium &m, uint32_t hard, int n, uint64_t seed) {
  InputRng rng(seed);
  std::vector<TestRay> rays;
  rays.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    TestRay &r = rays[size_t(i)];
    float a[3], b[3];
    for (int k = 0; k < 3; ++k) a[k] = float(-0.1 + 1.2 * rng.uniform());
    if (i % 2) {
      pnt_medium_hard_feature(hard, uint32_t(i), b);
      for (int k = 0; k < 3; ++k) b[k] += float(0.02 * (rng.uniform() - 0.5));
    } else {
      for (int k = 0; k < 3; ++k) b[k] = float(-0.1 + 1.2 * rng.uniform());
    }
    for (int k = 0; k < 3; ++k) {
      r.o[k] = a[k];
      r.d[k] = 2.0f * (b[k] - a[k]);  // t = 0.5 at b
    }
    pnt_medium_optical_depth(&m, r.o, r.d, r.t0, r.t1, &r.tau, nullptr);
  }
  return rays;
}

// Mean and standard error of a sample, streamed (Welford).
struct Stats {
  double n = 0, mean = 0, m2 = 0;
  void add(double x) {
    n += 1;
    const double d = x - mean;
    mean += d / n;
    m2 += d * (x - mean);
  }
  double variance() const { return n > 1 ? m2 / (n - 1) : 0.0; }
  double stderr_() const { return std::sqrt(variance() / n); }
};

inline pnt_tracker make_tracker(const pnt_grid *g, const pnt_medium *m,
                                pnt_majorant_mode mode = PNT_MAJORANT_FIXED,
                                pnt_recorder *rec = nullptr) {
  pnt_tracker t;
  pnt_tracker_init(&t, g, pnt_medium_density_fn, const_cast<pnt_medium *>(m));
  t.mode = mode;
  t.recorder = rec;
  return t;
}

// Runs `n` transmittance estimates cycling over `rays` and collects
// D = estimate - reference[ray] (reference = the expected value under test).
struct RunResult {
  Stats d;                 // estimate - reference
  Stats x;                 // the estimates themselves
  double evals_per_call = 0.0;
  uint64_t exceeded = 0;
};

inline RunResult run_transmittance(pnt_tracker &tr, pnt_transmittance_estimator est,
                                   const std::vector<TestRay> &rays,
                                   const std::vector<double> &reference, int n,
                                   uint64_t seed) {
  RunResult r;
  pnt_tracker_reset_counts(&tr);
  for (int i = 0; i < n; ++i) {
    const TestRay &ray = rays[size_t(i) % rays.size()];
    pnt_rng rng;
    pnt_rng_init(&rng, seed, uint32_t(i), 0, 0);
    float e = -1.0f;
    if (pnt_estimate_transmittance(&tr, est, ray.o, ray.d, ray.t0, ray.t1, &rng, &e) != PNT_OK)
      e = NAN;
    r.d.add(double(e) - reference[size_t(i) % rays.size()]);
    r.x.add(double(e));
  }
  r.evals_per_call = double(tr.counts.evaluations) / n;
  r.exceeded = tr.counts.exceeded;
  return r;
}

inline std::vector<double> transmittances(const std::vector<TestRay> &rays) {
  std::vector<double> t;
  for (const auto &r : rays) t.push_back(r.T());
  return t;
}

// exp(-int min(mu, majorant)) along each ray for the grid as it is now.
inline std::vector<double> clamped_transmittances(const pnt_medium &m, const pnt_grid *g,
                                                  const std::vector<TestRay> &rays) {
  std::vector<double> t;
  for (const auto &r : rays) {
    double tau = 0.0;
    pnt_medium_grid_clamped_depth(&m, g, r.o, r.d, r.t0, r.t1, &tau, nullptr);
    t.push_back(std::exp(-tau));
  }
  return t;
}

// A grid every cell of which bounds the medium: the exact oracle for the
// media that have one; for the cloud, 2x its densely sampled maximum
// everywhere (the tests check that no evaluation exceeded it).
inline Grid per_cell_max_grid(const pnt_medium &m, uint32_t res);
inline Grid bounding_grid(const pnt_medium &m, uint32_t res) {
  Grid g = per_cell_max_grid(m, res);
  if (m.kind == PNT_MEDIUM_CLOUD) {
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    float mx = 0.0f;
    pnt_medium_box_max(&m, lo, hi, &mx, nullptr);
    pnt_grid_fill(g.get(), 2.0f * mx);
  }
  return g;
}

// The per-cell maxima (for the cloud only its sampled estimate): the base of
// the non-bounding grids (a fraction of it) in the tests.
// (Cached per medium kind and resolution: the cloud's sampling is slow.)
inline Grid per_cell_max_grid(const pnt_medium &m, uint32_t res) {
  static std::map<std::pair<int, uint32_t>, std::vector<float>> cache;
  Grid g = unit_grid(res, 0.01f);
  auto &v = cache[{int(m.kind), res}];
  if (v.empty()) {
    pnt_medium_fill_oracle_grid(&m, g.get(), 1e-5f, 1e-3f, nullptr);
    v.assign(pnt_grid_majorants(g.get()), pnt_grid_majorants(g.get()) + pnt_grid_cell_count(g.get()));
  }
  pnt_grid_set_majorants(g.get(), v.data(), v.size());
  return g;
}

// Multiplies every majorant of the grid by `factor`.
inline void scale_grid(pnt_grid *g, float factor) {
  std::vector<float> v(pnt_grid_majorants(g), pnt_grid_majorants(g) + pnt_grid_cell_count(g));
  for (float &x : v) x = std::max(x * factor, 1e-4f);
  pnt_grid_set_majorants(g, v.data(), v.size());
}
