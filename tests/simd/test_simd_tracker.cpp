// SPDX-License-Identifier: Apache-2.0
// The SIMD tracker: unbiased on the exact media, the same semantics and
// random streams as the scalar tracker, every dispatched target, progressive
// discovery, recorder bookkeeping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "pnt/pnt_simd.h"
#include "sample_moments.h"
#include "tracker_test_rays.h"

namespace {

struct Medium {
  pnt_medium m;
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  explicit Medium(uint32_t index) {
    EXPECT_EQ(pnt_medium_standard(index, &m, voxels.data()), PNT_OK);
  }
};

pnt_grid *MakeGrid(uint32_t res, float initial, float delta_relative = 0.0f) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.delta_relative = delta_relative;
  d.resolution[0] = d.resolution[1] = d.resolution[2] = res;
  d.initial_majorant = initial;
  pnt_grid *g = nullptr;
  EXPECT_EQ(pnt_grid_create(&d, &g), PNT_OK);
  return g;
}

// n copies of one ray, with streams (seed, i, 0, 0).
struct Batch {
  std::vector<float> o, d;
  std::vector<pnt_rng> rngs;
  pnt_ray_batch rays{};
  Batch(size_t n, const float origin[3], const float dir[3], uint64_t seed) {
    for (size_t i = 0; i < n; ++i) {
      o.insert(o.end(), origin, origin + 3);
      d.insert(d.end(), dir, dir + 3);
      pnt_rng r;
      pnt_rng_init(&r, seed, (uint32_t)i, 0, 0);
      rngs.push_back(r);
    }
    rays.origins = o.data();
    rays.directions = d.data();
    rays.count = n;
  }
};

const float kOrigin[3] = {-0.2f, 0.13f, 0.31f};
const float kDir[3] = {1.0f, 0.52f, 0.27f}; // crosses the unit box obliquely


TEST(SimdTargets, ReportsCompiledAndChosen) {
  const std::string compiled = pnt_simd_compiled_targets();
  const std::string chosen = pnt_simd_chosen_target();
  EXPECT_FALSE(compiled.empty());
  EXPECT_NE(compiled.find(chosen), std::string::npos) << compiled << " / " << chosen;
  EXPECT_GE(pnt_simd_lanes(), 1u);
  EXPECT_EQ(pnt_simd_force_target("NO_SUCH_TARGET"), 0);
  std::printf("compiled: %s; chosen: %s (%u lanes)\n", compiled.c_str(), chosen.c_str(),
              pnt_simd_lanes());
}

// Every estimator on every standard medium, CLAMPED against a non-bounding
// coarse grid: the mean must match exp(-depth of the clamped medium).
class SimdUnbiased : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(SimdUnbiased, ClampedMatchesExactTransmittance) {
  const uint32_t medium_index = (uint32_t)std::get<0>(GetParam());
  const auto est = (pnt_transmittance_estimator)std::get<1>(GetParam());
  Medium med(medium_index);
  pnt_grid *grid = MakeGrid(6, 1.0f);
  // A majorant field that bounds some cells and not others.
  std::vector<float> maj(pnt_grid_cell_count(grid));
  for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.5f + 0.37f * (float)(c % 11);
  ASSERT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
  double tau = 0;
  ASSERT_EQ(pnt_medium_grid_clamped_depth(&med.m, grid, kOrigin, kDir, 0.0f, INFINITY,
                                          &tau, nullptr), PNT_OK);
  const double T = std::exp(-tau);
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, &med.m);
  tr.mode = PNT_MAJORANT_CLAMPED;
  Batch b(20000, kOrigin, kDir, 77 + medium_index);
  std::vector<float> est_out(b.rays.count);
  ASSERT_EQ(pnt_simd_estimate_transmittance(&tr, est, &b.rays, b.rngs.data(), est_out.data()),
            PNT_OK) << pnt_last_error_message();
  const Moments s = Stats(est_out);
  EXPECT_LT(std::fabs(s.mean - T), 4 * s.se + 1e-6)
      << pnt_medium_kind_name(med.m.kind) << " " << pnt_estimator_name(est) << ": mean "
      << s.mean << " T " << T << " se " << s.se;
  EXPECT_GT(tr.counts.evaluations, 0u);
  pnt_grid_destroy(grid);
}

INSTANTIATE_TEST_SUITE_P(AllMediaAndEstimators, SimdUnbiased,
                         ::testing::Combine(::testing::Range(0, PNT_MEDIUM_STANDARD_COUNT),
                                            ::testing::Range(0, PNT_ESTIMATOR_COUNT)));

// FIXED mode with oracle majorants (exact maxima): unbiased for the medium.
TEST(SimdFixed, OracleGridGivesTheMediumsTransmittance) {
  for (uint32_t index : {1u, 2u, 4u}) {
    Medium med(index);
    pnt_grid *grid = MakeGrid(8, 1.0f);
    ASSERT_EQ(pnt_medium_fill_oracle_grid(&med.m, grid, 1e-5f, 0.01f, nullptr), PNT_OK);
    double tau = 0;
    ASSERT_EQ(pnt_medium_optical_depth(&med.m, kOrigin, kDir, 0.0, INFINITY, &tau, nullptr),
              PNT_OK);
    pnt_simd_tracker tr;
    pnt_simd_tracker_init(&tr, grid, &med.m);
    Batch b(20000, kOrigin, kDir, 5);
    std::vector<float> out(b.rays.count);
    ASSERT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &b.rays, b.rngs.data(),
                                              out.data()), PNT_OK);
    const Moments s = Stats(out);
    EXPECT_LT(std::fabs(s.mean - std::exp(-tau)), 4 * s.se) << index;
    EXPECT_EQ(tr.counts.exceeded, 0u) << "oracle grid must bound medium " << index;
    pnt_grid_destroy(grid);
  }
}

// Same random streams as the scalar tracker: nearly every ray gets the same
// estimate and the same number of density evaluations, on every target.
TEST(SimdVsScalar, SameStreamsSameEstimatesOnEveryTarget) {
  std::istringstream targets(pnt_simd_compiled_targets());
  std::string target;
  int tested = 0;
  while (targets >> target) {
    if (!pnt_simd_force_target(target.c_str())) continue;
    ++tested;
    for (uint32_t index : {4u, 5u}) {
      Medium med(index);
      for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
        const auto est = (pnt_transmittance_estimator)e;
        pnt_grid *grid = MakeGrid(16, 0.01f);
        std::vector<float> maj(pnt_grid_cell_count(grid));
        for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.3f + 0.5f * (float)(c % 13);
        ASSERT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
        pnt_recorder *rec_simd = nullptr, *rec_scalar = nullptr;
        ASSERT_EQ(pnt_recorder_create(grid, &rec_simd), PNT_OK);
        ASSERT_EQ(pnt_recorder_create(grid, &rec_scalar), PNT_OK);
        // Many different rays.
        const size_t n = 3000;
        const TestRays start = TestRays::Assorted(n, 1, 0, 1.0f, false);
        const std::vector<float> &o = start.o, &d = start.d;
        std::vector<pnt_rng> rngs = start.rngs;
        pnt_ray_batch rays{o.data(), d.data(), nullptr, nullptr, n};
        pnt_simd_tracker st;
        pnt_simd_tracker_init(&st, grid, &med.m);
        st.mode = PNT_MAJORANT_PROGRESSIVE;
        st.recorder = rec_simd;
        std::vector<float> simd(n);
        ASSERT_EQ(pnt_simd_estimate_transmittance(&st, est, &rays, rngs.data(), simd.data()),
                  PNT_OK);
        pnt_tracker tr;
        pnt_tracker_init(&tr, grid, pnt_medium_density_fn, &med.m);
        tr.mode = PNT_MAJORANT_PROGRESSIVE;
        tr.recorder = rec_scalar;
        const SameAsScalar cmp = CompareWithScalar(&tr, est, start, simd, rngs);
        const size_t same = cmp.same, same_rng = cmp.same_rng;
        EXPECT_GE(same, n * 97 / 100) << target << " " << pnt_medium_kind_name(med.m.kind)
                                      << " " << pnt_estimator_name(est);
        EXPECT_GE(same_rng, n * 97 / 100) << target;
        const double ev_ratio = (double)st.counts.evaluations / (double)tr.counts.evaluations;
        EXPECT_NEAR(ev_ratio, 1.0, 0.01) << target;
        EXPECT_NEAR((double)st.counts.segments / (double)tr.counts.segments, 1.0, 0.01);
        // The recorder saw what pnt_clamp would have seen.
        pnt_recorder_counts cs, cc;
        pnt_recorder_get_counts(rec_simd, &cs);
        pnt_recorder_get_counts(rec_scalar, &cc);
        EXPECT_EQ(cs.evaluations, st.counts.evaluations);
        EXPECT_EQ(cs.clamps, st.counts.exceeded);
        EXPECT_NEAR((double)cs.clamps, (double)cc.clamps, 0.02 * (double)cc.clamps + 5);
        pnt_recorder_destroy(rec_simd);
        pnt_recorder_destroy(rec_scalar);
        pnt_grid_destroy(grid);
      }
    }
  }
  pnt_simd_force_target(nullptr);
  EXPECT_GE(tested, 2);
}

// Progressive discovery from 0.01 with the paper's policy (delta = 0.2).
// On the constant medium every hit sees the cell maximum, so the grid must
// end up bounding and the last passes clamp nothing. On the ramp the cell
// maxima sit on cell corners: every cell must be discovered up to delta, and
// most must bound (the last few approach their corner maximum slowly — an
// intrinsic tail of the technique, see docs/simd-opencl.md).
class SimdProgressive : public ::testing::TestWithParam<int> {};

TEST_P(SimdProgressive, DiscoveryFromTinyMajorants) {
  const bool constant = GetParam() == 0;
  Medium med(constant ? 0u : 1u);
  pnt_grid *grid = MakeGrid(8, 0.01f);
  pnt_recorder *rec = nullptr;
  ASSERT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, &med.m);
  tr.mode = PNT_MAJORANT_PROGRESSIVE;
  tr.recorder = rec;
  const size_t n = 100000; // cells start at 0.01: few tentative points each
  std::vector<float> o(3 * n), d(3 * n), out(n);
  std::vector<pnt_rng> rngs(n);
  uint32_t quiet = 0;
  int pass = 0;
  for (; pass < 40; ++pass) {
    for (size_t i = 0; i < n; ++i) {
      pnt_rng g;
      pnt_rng_init(&g, 3, (uint32_t)i, (uint32_t)pass, 9);
      RandomRayInUnitBox(&g, &o[3 * i], &d[3 * i]);
      pnt_rng_init(&rngs[i], 11, (uint32_t)i, (uint32_t)pass, 0);
    }
    pnt_ray_batch rays{o.data(), d.data(), nullptr, nullptr, n};
    ASSERT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays, rngs.data(),
                                              out.data()), PNT_OK);
    pnt_pass_stats stats;
    ASSERT_EQ(pnt_grid_end_pass(grid, &rec, 1, &stats), PNT_OK);
    quiet = stats.cells_exceeded == 0 ? quiet + 1 : 0;
    if (getenv("PNT_TEST_VERBOSE")) std::printf("pass %d: evals %llu clamps %llu exceeded %u raised %u\n", pass, (unsigned long long)stats.evaluations, (unsigned long long)stats.clamps, stats.cells_exceeded, stats.cells_raised);
  }
  uint32_t not_bounding = 0, not_within_delta = 0;
  for (uint32_t c = 0; c < pnt_grid_cell_count(grid); ++c) {
    float lo[3], hi[3], mx = 0;
    ASSERT_EQ(pnt_grid_cell_bounds(grid, c, lo, hi), PNT_OK);
    ASSERT_EQ(pnt_medium_box_max(&med.m, lo, hi, &mx, nullptr), PNT_OK);
    not_bounding += pnt_grid_majorant(grid, c) < mx;
    not_within_delta += pnt_grid_majorant(grid, c) + 0.2f < mx;
  }
  EXPECT_EQ(not_within_delta, 0u) << "after " << pass << " passes";
  if (constant) {
    EXPECT_EQ(not_bounding, 0u);
    EXPECT_GE(quiet, 3u);
  } else {
    EXPECT_LT(not_bounding, pnt_grid_cell_count(grid) / 10) << "after " << pass << " passes";
  }
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

INSTANTIATE_TEST_SUITE_P(ConstantAndRamp, SimdProgressive, ::testing::Values(0, 1));

TEST(SimdFreeFlight, DeltaTrackingEscapesWithProbabilityT) {
  Medium med(0);
  pnt_grid *grid = MakeGrid(4, 2.5f);
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, &med.m);
  Batch b(20000, kOrigin, kDir, 8);
  std::vector<pnt_collision> out(b.rays.count);
  ASSERT_EQ(pnt_simd_sample_free_flight(&tr, &b.rays, b.rngs.data(), out.data()), PNT_OK);
  double tau = 0;
  ASSERT_EQ(pnt_medium_optical_depth(&med.m, kOrigin, kDir, 0.0, INFINITY, &tau, nullptr),
            PNT_OK);
  std::vector<float> escaped(out.size());
  for (size_t i = 0; i < out.size(); ++i) {
    escaped[i] = out[i].collided ? 0.0f : 1.0f;
    if (out[i].collided) {
      ASSERT_GE(out[i].point[0], 0.0f);
      ASSERT_LE(out[i].point[0], 1.0f);
      ASSERT_EQ(out[i].density, 2.0f);
    }
  }
  const Moments s = Stats(escaped);
  EXPECT_LT(std::fabs(s.mean - std::exp(-tau)), 4 * s.se);
  pnt_grid_destroy(grid);
}

TEST(SimdErrors, BadInputIsAStatus) {
  Medium med(0);
  pnt_grid *grid = MakeGrid(4, 1.0f);
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, &med.m);
  float o[6] = {0.5f, 0.5f, NAN, 0.1f, 0.1f, 0.1f}, d[6] = {1, 0, 0, 1, 0, 0};
  pnt_rng rngs[2];
  pnt_rng_init(&rngs[0], 1, 0, 0, 0);
  pnt_rng_init(&rngs[1], 1, 1, 0, 0);
  pnt_ray_batch rays{o, d, nullptr, nullptr, 2};
  float out[2] = {-1, -1};
  EXPECT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays, rngs, out),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_GE(out[1], 0.0f);
  EXPECT_EQ(pnt_simd_estimate_transmittance(&tr, (pnt_transmittance_estimator)9, &rays, rngs,
                                            out), PNT_ERROR_INVALID_ARGUMENT);
  tr.mode = PNT_MAJORANT_PROGRESSIVE;
  EXPECT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays, rngs, out),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_estimate_transmittance(nullptr, PNT_ESTIMATOR_RATIO, &rays, rngs, out),
            PNT_ERROR_INVALID_ARGUMENT);
  pnt_grid_destroy(grid);
}

// The scalar trackers' work bound holds for the SIMD tracker too: a
// stationary ray (zero direction) with t_max = +inf inside the box would
// take forever; it stops with TOO_LARGE, estimate 0 / escaped weight 0,
// and the other rays of the batch are computed.
TEST(SimdErrors, WorkBoundStopsEndlessRays) {
  Medium med(0);                      // constant 2
  pnt_grid *grid = MakeGrid(4, 2.5f); // bounding: estimates in [0, 1]
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, &med.m);
  float o[6] = {0.5f, 0.5f, 0.5f, -0.5f, 0.5f, 0.5f}, d[6] = {0, 0, 0, 1, 0, 0};
  pnt_rng rngs[2];
  pnt_rng_init(&rngs[0], 1, 0, 0, 0);
  pnt_rng_init(&rngs[1], 1, 1, 0, 0);
  pnt_ray_batch rays{o, d, nullptr, nullptr, 2};
  float out[2] = {-1, -1};
  EXPECT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays, rngs, out),
            PNT_ERROR_TOO_LARGE);
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_GT(out[1], 0.0f);
  pnt_collision c[2];
  EXPECT_EQ(pnt_simd_sample_free_flight(&tr, &rays, rngs, c), PNT_ERROR_TOO_LARGE);
  EXPECT_EQ(c[0].collided == 0 ? c[0].weight : 0.0f, 0.0f);
  pnt_grid_destroy(grid);
}

}  // namespace
