/* SPDX-License-Identifier: Apache-2.0 */
// Small helpers shared by the core tests.
#pragma once
#include <pnt/pnt.h>

#include <cstdlib>
#include <memory>
#include <string>

struct GridDeleter {
  void operator()(pnt_grid *g) const { pnt_grid_destroy(g); }
};
struct RecorderDeleter {
  void operator()(pnt_recorder *r) const { pnt_recorder_destroy(r); }
};
using GridPtr = std::unique_ptr<pnt_grid, GridDeleter>;
using RecorderPtr = std::unique_ptr<pnt_recorder, RecorderDeleter>;

inline pnt_grid_desc make_desc(uint32_t rx, uint32_t ry, uint32_t rz, float lo = 0.0f,
                               float hi = 1.0f) {
  const float box_min[3] = {lo, lo, lo}, box_max[3] = {hi, hi, hi};
  pnt_grid_desc d;
  pnt_grid_desc_init_box(&d, box_min, box_max, rx);
  d.resolution[0] = rx;
  d.resolution[1] = ry;
  d.resolution[2] = rz;
  return d;
}

inline GridPtr make_grid(const pnt_grid_desc &d) {
  pnt_grid *g = nullptr;
  if (pnt_grid_create(&d, &g) != PNT_OK) return GridPtr();
  return GridPtr(g);
}

inline RecorderPtr make_recorder(const pnt_grid *g) {
  pnt_recorder *r = nullptr;
  if (pnt_recorder_create(g, &r) != PNT_OK) return RecorderPtr();
  return RecorderPtr(r);
}

inline std::string temp_path(const std::string &name) {
  const char *dir = std::getenv("PNT_TEST_TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/" + name;
}

// SplitMix64: a tiny deterministic generator for test inputs.
struct TestRng {
  uint64_t state;
  explicit TestRng(uint64_t seed) : state(seed) {}
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return (next() >> 11) * (1.0 / 9007199254740992.0); }
  float uniform(float lo, float hi) { return lo + float(uniform()) * (hi - lo); }
};
