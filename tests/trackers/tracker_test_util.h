// Shared helpers of the tracker tests: grids, the standard media, fixed test
// rays with reference transmittances, and running statistics.
#pragma once
#include <pnt/pnt.h>
#include <pnt_media.h>
#include <pnt_trackers.h>

#include <cmath>
#include <cstdint>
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
  pnt_grid_desc_init(&d);
  for (int k = 0; k < 3; ++k) {
    d.box_min[k] = 0.0f;
    d.box_max[k] = 1.0f;
    d.resolution[k] = res;
  }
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
  std::vector<float> voxels = std::vector<float>(PNT_MEDIA_STANDARD_VOXEL_COUNT);
  explicit Medium(uint32_t index) { pnt_media_standard(index, &m, voxels.data()); }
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

// n rays between random points of [-0.1, 1.1]^3 (most cross the box).
inline std::vector<TestRay> make_rays(const pnt_medium &m, int n, uint64_t seed) {
  InputRng rng(seed);
  std::vector<TestRay> rays(n);
  for (auto &r : rays) {
    for (int k = 0; k < 3; ++k) {
      const float a = float(-0.1 + 1.2 * rng.uniform());
      const float b = float(-0.1 + 1.2 * rng.uniform());
      r.o[k] = a;
      r.d[k] = b - a;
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
