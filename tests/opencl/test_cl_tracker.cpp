// SPDX-License-Identifier: Apache-2.0
// The OpenCL tracker: unbiased on the exact media, the same random streams
// and results as the scalar tracker, progressive discovery on the device.
#include <gtest/gtest.h>

#include "cl_test_env.h"

#include <cmath>
#include <vector>

#include "pnt/pnt_opencl.h"
#include "tracker_test_rays.h"

namespace {


struct Medium {
  pnt_medium m;
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  pnt_cl_medium *dev = nullptr;
  explicit Medium(uint32_t index) {
    EXPECT_EQ(pnt_medium_standard(index, &m, voxels.data()), PNT_OK);
    EXPECT_EQ(pnt_cl_medium_create(g_ctx, &m, &dev), PNT_OK) << pnt_last_error_message();
  }
  ~Medium() { pnt_cl_medium_destroy(dev); }
};

pnt_grid *MakeGrid(uint32_t res, float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = res;
  d.initial_majorant = initial;
  pnt_grid *g = nullptr;
  EXPECT_EQ(pnt_grid_create(&d, &g), PNT_OK);
  return g;
}

const float kOrigin[3] = {-0.2f, 0.13f, 0.31f};
const float kDir[3] = {1.0f, 0.52f, 0.27f};

class ClUnbiased : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(ClUnbiased, ClampedMatchesExactTransmittance) {
  const uint32_t index = (uint32_t)std::get<0>(GetParam());
  const auto est = (pnt_transmittance_estimator)std::get<1>(GetParam());
  Medium med(index);
  pnt_grid *grid = MakeGrid(6, 1.0f);
  std::vector<float> maj(pnt_grid_cell_count(grid));
  for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.5f + 0.37f * (float)(c % 11);
  ASSERT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
  double tau = 0;
  ASSERT_EQ(pnt_medium_grid_clamped_depth(&med.m, grid, kOrigin, kDir, 0.0f, INFINITY, &tau,
                                          nullptr), PNT_OK);
  const double T = std::exp(-tau);
  pnt_cl_recorder *rec = nullptr;
  ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &rec), PNT_OK);
  const size_t n = 20000;
  std::vector<float> o, d, out(n);
  std::vector<pnt_rng> rngs(n);
  for (size_t i = 0; i < n; ++i) {
    o.insert(o.end(), kOrigin, kOrigin + 3);
    d.insert(d.end(), kDir, kDir + 3);
    pnt_rng_init(&rngs[i], 77 + index, (uint32_t)i, 0, 0);
  }
  pnt_cl_trace_desc desc;
  pnt_cl_trace_desc_init(&desc);
  desc.estimator = est;
  desc.mode = PNT_MAJORANT_CLAMPED;
  ASSERT_EQ(pnt_cl_estimate_transmittance(rec, med.dev, &desc, o.data(), d.data(), nullptr,
                                          nullptr, n, rngs.data(), out.data()), PNT_OK)
      << pnt_last_error_message() << "\n" << pnt_cl_context_build_log(g_ctx);
  double s = 0, s2 = 0;
  for (float v : out) {
    s += v;
    s2 += (double)v * v;
  }
  const double mean = s / n, se = std::sqrt(std::max(0.0, s2 / n - mean * mean) / (n - 1));
  EXPECT_LT(std::fabs(mean - T), 4 * se + 1e-6)
      << pnt_medium_kind_name(med.m.kind) << " " << pnt_estimator_name(est) << ": mean " << mean
      << " T " << T << " se " << se;
  pnt_recorder_counts counts;
  pnt_cl_recorder_get_counts(rec, &counts);
  EXPECT_GT(counts.evaluations, 0u);
  pnt_cl_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

INSTANTIATE_TEST_SUITE_P(AllMediaAndEstimators, ClUnbiased,
                         ::testing::Combine(::testing::Range(0, PNT_MEDIUM_STANDARD_COUNT),
                                            ::testing::Range(0, PNT_ESTIMATOR_COUNT)));

// Same streams as the scalar tracker; the device recorder's merge equals the
// CPU recorder's up to the few rays where float rounding differs.
TEST(ClVsScalar, SameStreamsSameEstimatesAndRaises) {
  for (uint32_t index : {4u, 5u}) {
    Medium med(index);
    for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
      const auto est = (pnt_transmittance_estimator)e;
      pnt_grid *grid = MakeGrid(16, 0.01f);
      std::vector<float> maj(pnt_grid_cell_count(grid));
      for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.3f + 0.5f * (float)(c % 13);
      ASSERT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
      const size_t n = 3000;
      const TestRays start = TestRays::Assorted(n, 1, 0, 1.0f, false);
      const std::vector<float> &o = start.o, &d = start.d;
      std::vector<pnt_rng> rngs = start.rngs;
      pnt_cl_recorder *dev = nullptr;
      ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &dev), PNT_OK);
      pnt_cl_trace_desc desc;
      pnt_cl_trace_desc_init(&desc);
      desc.estimator = est;
      desc.mode = PNT_MAJORANT_PROGRESSIVE;
      std::vector<float> cl(n);
      ASSERT_EQ(pnt_cl_estimate_transmittance(dev, med.dev, &desc, o.data(), d.data(), nullptr,
                                              nullptr, n, rngs.data(), cl.data()), PNT_OK)
          << pnt_last_error_message();
      pnt_recorder *rec = nullptr;
      ASSERT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
      pnt_tracker tr;
      pnt_tracker_init(&tr, grid, pnt_medium_density_fn, &med.m);
      tr.mode = PNT_MAJORANT_PROGRESSIVE;
      tr.recorder = rec;
      const SameAsScalar cmp = CompareWithScalar(&tr, est, start, cl, rngs);
      const size_t same = cmp.same, same_rng = cmp.same_rng;
      EXPECT_GE(same, n * 97 / 100) << pnt_medium_kind_name(med.m.kind) << " "
                                    << pnt_estimator_name(est);
      EXPECT_GE(same_rng, n * 97 / 100);
      pnt_recorder_counts dc, cc;
      pnt_cl_recorder_get_counts(dev, &dc);
      pnt_recorder_get_counts(rec, &cc);
      EXPECT_NEAR((double)dc.evaluations, (double)cc.evaluations, 0.01 * (double)cc.evaluations);
      EXPECT_NEAR((double)dc.clamps, (double)cc.clamps, 0.03 * (double)cc.clamps + 5);
      // Both merges: nearly all cells get the same raised majorant.
      std::vector<float> dev_max(maj.size());
      ASSERT_EQ(pnt_cl_recorder_read_max_densities(dev, dev_max.data(), maj.size()), PNT_OK);
      size_t cells_same = 0;
      for (uint32_t c = 0; c < maj.size(); ++c)
        cells_same += std::fabs(dev_max[c] - pnt_recorder_max_density(rec, c)) <= 1e-4f;
      EXPECT_GE(cells_same, maj.size() * 99 / 100);
      pnt_recorder_destroy(rec);
      pnt_cl_recorder_destroy(dev);
      pnt_grid_destroy(grid);
    }
  }
}

// Progressive discovery from 0.01 on the device, merged by the host.
TEST(ClProgressive, DiscoveryFromTinyMajorantsBoundsTheConstantMedium) {
  Medium med(0);
  pnt_grid *grid = MakeGrid(8, 0.01f);
  pnt_cl_recorder *dev = nullptr;
  ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &dev), PNT_OK);
  pnt_cl_trace_desc desc;
  pnt_cl_trace_desc_init(&desc);
  desc.mode = PNT_MAJORANT_PROGRESSIVE;
  const size_t n = 100000; // cells start at 0.01: few tentative points each
  std::vector<float> o(3 * n), d(3 * n), out(n);
  std::vector<pnt_rng> rngs(n);
  uint64_t last_clamps = 1;
  for (int pass = 0; pass < 40; ++pass) {
    for (size_t i = 0; i < n; ++i) {
      pnt_rng g;
      pnt_rng_init(&g, 3, (uint32_t)i, (uint32_t)pass, 9);
      RandomRayInUnitBox(&g, &o[3 * i], &d[3 * i]);
      pnt_rng_init(&rngs[i], 11, (uint32_t)i, (uint32_t)pass, 0);
    }
    ASSERT_EQ(pnt_cl_recorder_begin_pass(dev), PNT_OK);
    ASSERT_EQ(pnt_cl_estimate_transmittance(dev, med.dev, &desc, o.data(), d.data(), nullptr,
                                            nullptr, n, rngs.data(), out.data()), PNT_OK);
    pnt_pass_stats stats;
    ASSERT_EQ(pnt_cl_recorder_end_pass(dev, &stats), PNT_OK) << pnt_last_error_message();
    last_clamps = stats.clamps;
  }
  uint32_t not_bounding = 0;
  for (uint32_t c = 0; c < pnt_grid_cell_count(grid); ++c)
    not_bounding += pnt_grid_majorant(grid, c) < med.m.constant;
  EXPECT_EQ(not_bounding, 0u);
  EXPECT_EQ(last_clamps, 0u);
  pnt_cl_recorder_destroy(dev);
  pnt_grid_destroy(grid);
}

}  // namespace

// The bias indicator on the device: the walked majorant path and its part in
// cells at the initial majorant equal the scalar tracker's, on a grid with
// every third cell raised, for every estimator, walking on (every ray walks
// the whole box: equal to float rounding) and stopping at a settled weight
// or a collision (the few rays where rounding flips a decision differ: 2%);
// the device counts carry it to pnt_grid_end_pass_dense.
TEST(ClPath, WalkedPathEqualsScalarAndReachesThePassStats) {
  for (uint32_t index : {0u, 2u, 4u}) {
    Medium med(index);
    for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
      for (int walk_on = 0; walk_on < 2; ++walk_on) {
        const auto est = (pnt_transmittance_estimator)e;
        pnt_grid *grid = MakeGrid(8, 0.5f);
        std::vector<float> maj(pnt_grid_cell_count(grid), 0.5f);
        for (size_t c = 0; c < maj.size(); c += 3) maj[c] = 1.0f + 2.0f * (float)(c % 5);
        ASSERT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
        const size_t n = 1000;
        const TestRays start = TestRays::Assorted(n, 3, 1, 1.0f, false);
        std::vector<pnt_rng> rngs = start.rngs;
        pnt_cl_recorder *dev = nullptr;
        ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &dev), PNT_OK);
        pnt_cl_trace_desc desc;
        pnt_cl_trace_desc_init(&desc);
        desc.estimator = est;
        desc.mode = PNT_MAJORANT_PROGRESSIVE;
        desc.walk_on = walk_on;
        std::vector<float> cl(n);
        ASSERT_EQ(pnt_cl_estimate_transmittance(dev, med.dev, &desc, start.o.data(),
                                                start.d.data(), nullptr, nullptr, n,
                                                rngs.data(), cl.data()), PNT_OK);
        pnt_recorder *rec = nullptr;
        ASSERT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
        pnt_tracker tr;
        pnt_tracker_init(&tr, grid, pnt_medium_density_fn, &med.m);
        tr.mode = PNT_MAJORANT_PROGRESSIVE;
        tr.recorder = rec;
        tr.walk_on = walk_on;
        const SameAsScalar cmp = CompareWithScalar(&tr, est, start, cl, rngs);
        EXPECT_GE(cmp.same_rng, n * 97 / 100);
        pnt_recorder_counts dc;
        pnt_cl_recorder_get_counts(dev, &dc);
        const bool whole = walk_on && est != PNT_ESTIMATOR_TRACK_LENGTH;
        const double tol = whole ? 1e-5 : 0.02;
        const double p = tr.counts.path_length, q = tr.counts.initial_path_length;
        EXPECT_NEAR(dc.path_length, p, tol * p) << index << " " << pnt_estimator_name(est);
        EXPECT_NEAR(dc.initial_path_length, q, tol * p) << index << " " << pnt_estimator_name(est);
        EXPECT_GT(q, 0.2 * p);
        EXPECT_LT(q, 0.9 * p);
        pnt_pass_stats st;
        ASSERT_EQ(pnt_cl_recorder_end_pass(dev, &st), PNT_OK);
        EXPECT_DOUBLE_EQ(st.path_length, dc.path_length);
        EXPECT_NEAR(st.initial_path_fraction, q / p, 2 * tol);
        pnt_recorder_destroy(rec);
        pnt_cl_recorder_destroy(dev);
        pnt_grid_destroy(grid);
      }
    }
  }
}
