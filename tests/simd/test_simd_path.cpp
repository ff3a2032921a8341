// SPDX-License-Identifier: Apache-2.0
// The bias indicator of the SIMD tracker: the walked majorant path and its
// part in cells still at the initial majorant, per ray equal (to float
// rounding) to the scalar tracker's, for every estimator and free flight,
// on a progressive grid with some cells raised; and handed to the recorder.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "pnt/pnt_simd.h"
#include "tracker_test_rays.h"

namespace {

constexpr float kInitial = 0.5f;

// 8^3 grid at kInitial with every third cell raised (some far above the
// density, some barely: the low ones clamp, so walks stop early too).
pnt_grid *RaisedGrid() {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = 8;
  d.initial_majorant = kInitial;
  pnt_grid *g = nullptr;
  EXPECT_EQ(pnt_grid_create(&d, &g), PNT_OK);
  std::vector<float> maj(pnt_grid_cell_count(g), kInitial);
  for (size_t c = 0; c < maj.size(); c += 3) maj[c] = 1.0f + 2.0f * (float)(c % 5);
  EXPECT_EQ(pnt_grid_set_majorants(g, maj.data(), maj.size()), PNT_OK);
  return g;
}

struct Path {
  double length = 0, initial = 0;
  uint32_t counter = 0;
};

// One ray through the scalar tracker (task < 0: free flight).
Path Scalar(pnt_tracker *tr, int task, const TestRays &r, size_t i) {
  const double l0 = tr->counts.path_length, q0 = tr->counts.initial_path_length;
  pnt_rng rng = r.rngs[i];
  if (task < 0) {
    pnt_collision c;
    EXPECT_EQ(pnt_sample_free_flight(tr, PNT_FREE_FLIGHT_DELTA, &r.o[3 * i], &r.d[3 * i], 0.0f,
                                     INFINITY, &rng, &c), PNT_OK);
  } else {
    float e;
    EXPECT_EQ(pnt_estimate_transmittance(tr, (pnt_transmittance_estimator)task, &r.o[3 * i],
                                         &r.d[3 * i], 0.0f, INFINITY, &rng, &e), PNT_OK);
  }
  return {tr->counts.path_length - l0, tr->counts.initial_path_length - q0, rng.counter};
}

// The same ray alone in a SIMD batch.
Path Simd(pnt_simd_tracker *st, int task, const TestRays &r, size_t i) {
  const double l0 = st->counts.path_length, q0 = st->counts.initial_path_length;
  pnt_rng rng = r.rngs[i];
  const pnt_ray_batch b{&r.o[3 * i], &r.d[3 * i], nullptr, nullptr, 1};
  if (task < 0) {
    pnt_collision c;
    EXPECT_EQ(pnt_simd_sample_free_flight(st, &b, &rng, &c), PNT_OK);
  } else {
    float e;
    EXPECT_EQ(pnt_simd_estimate_transmittance(st, (pnt_transmittance_estimator)task, &b, &rng,
                                              &e), PNT_OK);
  }
  return {st->counts.path_length - l0, st->counts.initial_path_length - q0, rng.counter};
}

bool Close(double a, double b) { return std::fabs(a - b) <= 1e-5 * (1.0 + std::fabs(b)); }

TEST(SimdPath, PerRayPathEqualsScalarForEveryEstimatorAndFreeFlight) {
  for (uint32_t index : {0u, 2u, 4u}) { // constant, gaussians, voxels
    pnt_medium m;
    std::vector<float> voxels(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
    ASSERT_EQ(pnt_medium_standard(index, &m, voxels.data()), PNT_OK);
    for (int task = -1; task < PNT_ESTIMATOR_COUNT; ++task) {
      pnt_grid *grid = RaisedGrid();
      pnt_recorder *rs = nullptr, *rc = nullptr;
      ASSERT_EQ(pnt_recorder_create(grid, &rs), PNT_OK);
      ASSERT_EQ(pnt_recorder_create(grid, &rc), PNT_OK);
      pnt_tracker tr;
      pnt_tracker_init(&tr, grid, pnt_medium_density_fn, &m);
      tr.mode = PNT_MAJORANT_PROGRESSIVE;
      tr.recorder = rc;
      tr.walk_on = 0; // settled weights stop the walk: the stopping point matters
      pnt_simd_tracker st;
      pnt_simd_tracker_init(&st, grid, &m);
      st.mode = PNT_MAJORANT_PROGRESSIVE;
      st.recorder = rs;
      st.walk_on = 0;
      const size_t n = 300;
      // not unit length: the path is in world length (|d| x parameter)
      const TestRays rays = TestRays::Assorted(n, 3, 1, 1.0f, false);
      size_t same_walk = 0, equal = 0, partial = 0;
      for (size_t i = 0; i < n; ++i) {
        const Path a = Scalar(&tr, task, rays, i), b = Simd(&st, task, rays, i);
        if (a.counter != b.counter) continue; // a float flip changed a decision
        ++same_walk;
        equal += Close(b.length, a.length) && Close(b.initial, a.initial);
        partial += a.initial > 0 && a.initial < a.length;
      }
      const char *what = task < 0 ? "free flight" : pnt_estimator_name((pnt_transmittance_estimator)task);
      EXPECT_GE(same_walk, n * 97 / 100) << index << " " << what;
      EXPECT_EQ(equal, same_walk) << index << " " << what;
      EXPECT_GT(partial, n / 4) << "rays cross raised and initial cells";
      // Totals, and the recorder got the same path (progressive: once per batch).
      EXPECT_NEAR(st.counts.path_length, tr.counts.path_length, 0.02 * tr.counts.path_length);
      pnt_recorder_counts cs, cc;
      pnt_recorder_get_counts(rs, &cs);
      pnt_recorder_get_counts(rc, &cc);
      EXPECT_DOUBLE_EQ(cs.path_length, st.counts.path_length);
      EXPECT_DOUBLE_EQ(cs.initial_path_length, st.counts.initial_path_length);
      EXPECT_DOUBLE_EQ(cc.path_length, tr.counts.path_length);
      pnt_recorder_destroy(rs);
      pnt_recorder_destroy(rc);
      pnt_grid_destroy(grid);
    }
  }
}

// A whole batch reports the sum of its rays' paths (lanes that take the
// next ray keep their own sums), on a fresh grid: everything is initial.
TEST(SimdPath, BatchSumsItsRaysOnAFreshGrid) {
  pnt_medium m;
  ASSERT_EQ(pnt_medium_standard(2, &m, nullptr), PNT_OK);
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = 8;
  d.initial_majorant = kInitial;
  pnt_grid *grid = nullptr;
  ASSERT_EQ(pnt_grid_create(&d, &grid), PNT_OK);
  const size_t n = 2000;
  const TestRays rays = TestRays::Assorted(n, 4, 2, 1.0f, true);
  std::vector<pnt_rng> rngs = rays.rngs;
  std::vector<float> est(n);
  const pnt_ray_batch b{rays.o.data(), rays.d.data(), nullptr, nullptr, n};
  pnt_simd_tracker st;
  pnt_simd_tracker_init(&st, grid, &m);
  st.mode = PNT_MAJORANT_CLAMPED; // the indicator counts in every mode
  std::vector<double> ray_path(n, -1.0), ray_initial(n, -1.0);
  st.ray_path_lengths = ray_path.data();
  st.ray_initial_path_lengths = ray_initial.data();
  ASSERT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RATIO, &b, rngs.data(), est.data()),
            PNT_OK);
  pnt_tracker tr;
  pnt_tracker_init(&tr, grid, pnt_medium_density_fn, &m);
  tr.mode = PNT_MAJORANT_CLAMPED;
  const SameAsScalar cmp = CompareWithScalar(&tr, PNT_ESTIMATOR_RATIO, rays, est, rngs);
  EXPECT_GE(cmp.same_rng, n * 97 / 100);
  // walk_on: every ray walks the whole box, no stopping point to differ
  EXPECT_NEAR(st.counts.path_length, tr.counts.path_length, 1e-5 * tr.counts.path_length);
  EXPECT_GT(st.counts.path_length, 0.2 * (double)n);
  EXPECT_DOUBLE_EQ(st.counts.initial_path_length, st.counts.path_length);
  // The per-ray outputs: each ray's own path, summing to the counts.
  double sum = 0;
  size_t equal = 0;
  for (size_t i = 0; i < n; ++i) {
    sum += ray_path[i];
    const Path a = Scalar(&tr, PNT_ESTIMATOR_RATIO, rays, i);
    equal += Close(ray_path[i], a.length) && Close(ray_initial[i], a.initial);
  }
  EXPECT_NEAR(sum, st.counts.path_length, 1e-9 * sum);
  EXPECT_EQ(equal, n);
  pnt_grid_destroy(grid);
}

}  // namespace
