/* SPDX-License-Identifier: Apache-2.0 */
// Shared by the SIMD and OpenCL tracker tests and pnt-bench-trackers: batches
// of rays with their random streams, and the "same estimates as the scalar
// tracker" count.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <pnt/pnt_trackers.h>

// A point in the unit cube and a uniform direction on the unit sphere, five
// draws of g in this order (the benchmarks' and tests' random rays).
inline void RandomRayInUnitBox(pnt_rng *g, float o[3], float d[3]) {
  for (int k = 0; k < 3; ++k) o[k] = pnt_rng_next_float(g);
  const float z = 2 * pnt_rng_next_float(g) - 1, phi = 6.2831853f * pnt_rng_next_float(g);
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  d[0] = r * std::cos(phi);
  d[1] = r * std::sin(phi);
  d[2] = z;
}

struct TestRays {
  std::vector<float> o, d;
  std::vector<pnt_rng> rngs;
  size_t n = 0;

  // n rays entering the unit box from x = -0.5 in assorted directions:
  // geometry from streams (99, i, geometry_pass, 2), d = (1, u*2s-s, u*2s-s)
  // (unit length if `normalize`), ray streams (1234, i, stream_pass, 0).
  static TestRays Assorted(size_t count, uint32_t geometry_pass, uint32_t stream_pass,
                           float spread, bool normalize) {
    TestRays r;
    r.n = count;
    r.o.resize(3 * count);
    r.d.resize(3 * count);
    r.rngs.resize(count);
    for (size_t i = 0; i < count; ++i) {
      pnt_rng g;
      pnt_rng_init(&g, 99, (uint32_t)i, geometry_pass, 2);
      for (int k = 0; k < 3; ++k) {
        r.o[3 * i + k] = pnt_rng_next_float(&g) * 0.8f + 0.1f;
        r.d[3 * i + k] = pnt_rng_next_float(&g) * 2.0f * spread - spread;
      }
      r.o[3 * i] = -0.5f;
      r.d[3 * i] = 1.0f;
      if (normalize) {
        float len = 0;
        for (int k = 0; k < 3; ++k) len += r.d[3 * i + k] * r.d[3 * i + k];
        for (int k = 0; k < 3; ++k) r.d[3 * i + k] /= std::sqrt(len);
      }
      pnt_rng_init(&r.rngs[i], 1234, (uint32_t)i, stream_pass, 0);
    }
    return r;
  }

  // n copies of one ray, streams (seed, i, 0, 0).
  static TestRays Copies(size_t count, const float origin[3], const float dir[3],
                         uint64_t seed) {
    TestRays r;
    r.n = count;
    r.rngs.resize(count);
    for (size_t i = 0; i < count; ++i) {
      r.o.insert(r.o.end(), origin, origin + 3);
      r.d.insert(r.d.end(), dir, dir + 3);
      pnt_rng_init(&r.rngs[i], seed, (uint32_t)i, 0, 0);
    }
    return r;
  }
};

// The scalar tracker on the same rays from the same starting streams,
// compared with another tracker's estimates and advanced streams: how many
// estimates agree (relative 1e-4) and how many streams ended at the same
// counter. Float rounding of log/exp or of a segment end may flip a rare
// decision, so callers ask for >= 97% of each.
struct SameAsScalar {
  size_t same = 0, same_rng = 0;
};

inline SameAsScalar CompareWithScalar(pnt_tracker *tr, pnt_transmittance_estimator est,
                                      const TestRays &start, const std::vector<float> &other,
                                      const std::vector<pnt_rng> &other_rngs) {
  SameAsScalar r;
  std::vector<pnt_rng> rngs = start.rngs;
  for (size_t i = 0; i < start.n; ++i) {
    float scalar = -1.0f;
    if (pnt_estimate_transmittance(tr, est, &start.o[3 * i], &start.d[3 * i], 0.0f, INFINITY,
                                   &rngs[i], &scalar) != PNT_OK)
      continue;
    r.same += std::fabs(other[i] - scalar) <= 1e-4f * (1.0f + std::fabs(scalar));
    r.same_rng += i < other_rngs.size() && rngs[i].counter == other_rngs[i].counter;
  }
  return r;
}
