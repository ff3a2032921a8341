// Shared by the SIMD and OpenCL tracker tests: a batch of assorted rays
// with their random streams, the same copy of one ray n times, and the
// "same estimates as the scalar tracker" count.
#pragma once

#include <cmath>
#include <vector>

#include "pnt_trackers.h"

// n rays entering the unit box from x = -0.5 in assorted directions (unit
// length); streams (1234, i, pass, 0).
struct TestRays {
  std::vector<float> o, d;
  std::vector<pnt_rng> rngs;
  size_t n;
  TestRays(size_t count, uint32_t pass) : o(3 * count), d(3 * count), rngs(count), n(count) {
    for (size_t i = 0; i < n; ++i) {
      pnt_rng g;
      pnt_rng_init(&g, 99, (uint32_t)i, pass, 2);
      for (int k = 0; k < 3; ++k) {
        o[3 * i + k] = pnt_rng_next_float(&g) * 0.8f + 0.1f;
        d[3 * i + k] = pnt_rng_next_float(&g) * 1.2f - 0.6f;
      }
      o[3 * i] = -0.5f;
      d[3 * i] = 1.0f;
      float len = 0;
      for (int k = 0; k < 3; ++k) len += d[3 * i + k] * d[3 * i + k];
      for (int k = 0; k < 3; ++k) d[3 * i + k] /= std::sqrt(len);
      pnt_rng_init(&rngs[i], 1234, (uint32_t)i, pass, 0);
    }
  }
  // n copies of one ray, streams (seed, i, 0, 0).
  TestRays(size_t count, const float origin[3], const float dir[3], uint64_t seed)
      : rngs(count), n(count) {
    for (size_t i = 0; i < n; ++i) {
      o.insert(o.end(), origin, origin + 3);
      d.insert(d.end(), dir, dir + 3);
      pnt_rng_init(&rngs[i], seed, (uint32_t)i, 0, 0);
    }
  }
};

// The scalar tracker's estimates for the same rays and streams (the streams
// of `rays` are left untouched: a copy advances).
inline std::vector<float> ScalarEstimates(pnt_tracker *tr, pnt_transmittance_estimator est,
                                          const TestRays &rays) {
  std::vector<float> out(rays.n);
  std::vector<pnt_rng> rngs = rays.rngs;
  for (size_t i = 0; i < rays.n; ++i)
    if (pnt_estimate_transmittance(tr, est, &rays.o[3 * i], &rays.d[3 * i], 0.0f, INFINITY,
                                   &rngs[i], &out[i]) != PNT_OK)
      out[i] = -1.0f;
  return out;
}

// How many estimates agree (relative 1e-4): float rounding of log/exp or a
// segment end may flip a rare decision, so callers ask for >= 97%.
inline size_t SameCount(const std::vector<float> &a, const std::vector<float> &b) {
  size_t same = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    same += std::fabs(a[i] - b[i]) <= 1e-4f * (1.0f + std::fabs(b[i]));
  return same;
}
