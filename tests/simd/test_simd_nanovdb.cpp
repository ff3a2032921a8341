// SPDX-License-Identifier: Apache-2.0
// The SIMD tracker on a NanoVDB grid: unbiased against the exact optical
// depth of the interpolated fog sphere, the same streams and results as the
// scalar tracker on pnt_vdb_density (adapters/vdb) on every target, bad
// grids as a status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "nanovdb_test_volume.h"
#include "pnt/pnt_simd.h"
#include "sample_moments.h"

namespace {

using pnt_test::NanoVdbSphere;

const NanoVdbSphere &Sphere() {
  static NanoVdbSphere s;
  return s;
}

// Off-centre through the sphere: optical depth ~1.7.
const float kOrigin[3] = {-1.6f, -0.5f, -0.3f};
const float kDir[3] = {1.0f, 0.35f, 0.2f};


TEST(SimdNanoVdb, TheVolumeLoads) {
  ASSERT_TRUE(pnt_simd_has_nanovdb());
  ASSERT_NE(Sphere().volume, nullptr) << Sphere().error;
  const double tau = Sphere().OpticalDepth(kOrigin, kDir);
  EXPECT_GT(tau, 0.5);
  EXPECT_LT(tau, 4.0);
  // A ray that misses the sphere sees nothing.
  const float o[3] = {-1.6f, 1.3f, 1.3f}, d[3] = {1, 0, 0};
  EXPECT_EQ(Sphere().OpticalDepth(o, d), 0.0);
}

// FIXED mode with oracle majorants: every estimator is unbiased for the
// interpolated grid (the negative control below shows the test can fail).
class SimdNanoVdbUnbiased : public ::testing::TestWithParam<int> {};

TEST_P(SimdNanoVdbUnbiased, OracleGridGivesTheExactTransmittance) {
  const auto est = (pnt_transmittance_estimator)GetParam();
  const NanoVdbSphere &sph = Sphere();
  ASSERT_NE(sph.volume, nullptr) << sph.error;
  pnt_grid *grid = sph.MakeGrid(16, 1.0f, true);
  ASSERT_NE(grid, nullptr);
  const double T = std::exp(-sph.OpticalDepth(kOrigin, kDir));
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, nullptr);
  tr.nanovdb_grid = sph.data();
  const size_t n = 20000;
  std::vector<float> o, d, out(n);
  std::vector<pnt_rng> rngs(n);
  for (size_t i = 0; i < n; ++i) {
    o.insert(o.end(), kOrigin, kOrigin + 3);
    d.insert(d.end(), kDir, kDir + 3);
    pnt_rng_init(&rngs[i], 31 + GetParam(), (uint32_t)i, 0, 0);
  }
  pnt_ray_batch rays{o.data(), d.data(), nullptr, nullptr, n};
  ASSERT_EQ(pnt_simd_estimate_transmittance(&tr, est, &rays, rngs.data(), out.data()), PNT_OK)
      << pnt_last_error_message();
  const Moments s = Stats(out);
  EXPECT_LT(std::fabs(s.mean - T), 4 * s.se + 1e-6)
      << pnt_estimator_name(est) << ": mean " << s.mean << " T " << T << " se " << s.se;
  if (std::getenv("PNT_TEST_VERBOSE"))
    std::printf("%s: mean %.5f se %.5f T %.5f evals/ray %.2f\n", pnt_estimator_name(est), s.mean,
                s.se, T, (double)tr.counts.evaluations / n);
  EXPECT_EQ(tr.counts.exceeded, 0u) << "the oracle grid must bound the grid's density";
  EXPECT_GT(tr.counts.evaluations, n);
  pnt_grid_destroy(grid);
}

INSTANTIATE_TEST_SUITE_P(AllEstimators, SimdNanoVdbUnbiased,
                         ::testing::Range(0, PNT_ESTIMATOR_COUNT));

// Negative control: delta tracking in FIXED mode under majorants of 0.3
// (the density inside is 1) clamps implicitly and must be detectably biased
// by the same 4-standard-error criterion.
TEST(SimdNanoVdbUnbiased, NonBoundingFixedDeltaTrackingIsCaught) {
  const NanoVdbSphere &sph = Sphere();
  ASSERT_NE(sph.volume, nullptr) << sph.error;
  pnt_grid *grid = sph.MakeGrid(16, 0.3f, false);
  const double T = std::exp(-sph.OpticalDepth(kOrigin, kDir));
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, nullptr);
  tr.nanovdb_grid = sph.data();
  const size_t n = 20000;
  std::vector<float> o, d, out(n);
  std::vector<pnt_rng> rngs(n);
  for (size_t i = 0; i < n; ++i) {
    o.insert(o.end(), kOrigin, kOrigin + 3);
    d.insert(d.end(), kDir, kDir + 3);
    pnt_rng_init(&rngs[i], 3, (uint32_t)i, 0, 0);
  }
  pnt_ray_batch rays{o.data(), d.data(), nullptr, nullptr, n};
  ASSERT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_TRACK_LENGTH, &rays, rngs.data(),
                                            out.data()), PNT_OK);
  const Moments s = Stats(out);
  EXPECT_GT(std::fabs(s.mean - T), 4 * s.se) << "mean " << s.mean << " T " << T;
  pnt_grid_destroy(grid);
}

// Same random streams as the scalar tracker with pnt_vdb_density as its
// black box, PROGRESSIVE against a non-bounding grid, on every target: the
// estimates, draws, evaluation and clamp counts and recorded cells agree
// (up to the few rays where a float rounding flips a decision).
TEST(SimdNanoVdbVsScalar, SameStreamsSameEstimatesOnEveryTarget) {
  const NanoVdbSphere &sph = Sphere();
  ASSERT_NE(sph.volume, nullptr) << sph.error;
  std::istringstream targets(pnt_simd_compiled_targets());
  std::string target;
  int tested = 0;
  const size_t n = 2000;
  std::vector<float> o(3 * n), d(3 * n);
  for (size_t i = 0; i < n; ++i) {
    pnt_rng g;
    pnt_rng_init(&g, 5, (uint32_t)i, 1, 2);
    for (int k = 0; k < 3; ++k) {
      o[3 * i + k] = sph.lo[k] + (sph.hi[k] - sph.lo[k]) * pnt_rng_next_float(&g);
      d[3 * i + k] = 2.0f * pnt_rng_next_float(&g) - 1.0f;
    }
  }
  while (targets >> target) {
    if (!pnt_simd_force_target(target.c_str())) continue;
    ++tested;
    for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
      const auto est = (pnt_transmittance_estimator)e;
      pnt_grid *grid = sph.MakeGrid(12, 0.01f, false);
      std::vector<float> maj(pnt_grid_cell_count(grid));
      for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.2f + 0.3f * (float)(c % 7);
      ASSERT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
      pnt_recorder *rec_simd = nullptr, *rec_scalar = nullptr;
      ASSERT_EQ(pnt_recorder_create(grid, &rec_simd), PNT_OK);
      ASSERT_EQ(pnt_recorder_create(grid, &rec_scalar), PNT_OK);
      std::vector<pnt_rng> rngs(n), rngs2(n);
      for (size_t i = 0; i < n; ++i) {
        pnt_rng_init(&rngs[i], 4321, (uint32_t)i, 0, 0);
        rngs2[i] = rngs[i];
      }
      pnt_ray_batch rays{o.data(), d.data(), nullptr, nullptr, n};
      pnt_simd_tracker st;
      pnt_simd_tracker_init(&st, grid, nullptr);
      st.nanovdb_grid = sph.data();
      st.mode = PNT_MAJORANT_PROGRESSIVE;
      st.recorder = rec_simd;
      std::vector<float> simd(n), scalar(n);
      ASSERT_EQ(pnt_simd_estimate_transmittance(&st, est, &rays, rngs.data(), simd.data()),
                PNT_OK) << pnt_last_error_message();
      pnt_tracker tr;
      pnt_tracker_init(&tr, grid, pnt_test::VdbDensityFn, sph.volume);
      tr.mode = PNT_MAJORANT_PROGRESSIVE;
      tr.recorder = rec_scalar;
      size_t same = 0, same_rng = 0;
      for (size_t i = 0; i < n; ++i) {
        ASSERT_EQ(pnt_estimate_transmittance(&tr, est, &o[3 * i], &d[3 * i], 0.0f, INFINITY,
                                             &rngs2[i], &scalar[i]), PNT_OK);
        same += std::fabs(simd[i] - scalar[i]) <= 1e-4f * (1.0f + std::fabs(scalar[i]));
        same_rng += rngs[i].counter == rngs2[i].counter;
      }
      if (std::getenv("PNT_TEST_VERBOSE"))
        std::printf("%s %s: same %zu same_rng %zu evals %llu/%llu clamps %llu\n", target.c_str(),
                    pnt_estimator_name(est), same, same_rng,
                    (unsigned long long)st.counts.evaluations,
                    (unsigned long long)tr.counts.evaluations,
                    (unsigned long long)tr.counts.exceeded);
      EXPECT_GE(same, n * 97 / 100) << target << " " << pnt_estimator_name(est);
      EXPECT_GE(same_rng, n * 97 / 100) << target << " " << pnt_estimator_name(est);
      EXPECT_NEAR((double)st.counts.evaluations / (double)tr.counts.evaluations, 1.0, 0.01)
          << target;
      EXPECT_GT(tr.counts.exceeded, 0u) << "the grid must not bound (clamps exercised)";
      pnt_recorder_counts cs, cc;
      pnt_recorder_get_counts(rec_simd, &cs);
      pnt_recorder_get_counts(rec_scalar, &cc);
      EXPECT_EQ(cs.evaluations, st.counts.evaluations);
      EXPECT_NEAR((double)cs.clamps, (double)cc.clamps, 0.02 * (double)cc.clamps + 5) << target;
      size_t cells_same = 0;
      for (uint32_t c = 0; c < maj.size(); ++c)
        cells_same += std::fabs(pnt_recorder_max_density(rec_simd, c) -
                                pnt_recorder_max_density(rec_scalar, c)) <= 1e-4f;
      EXPECT_GE(cells_same, maj.size() * 99 / 100) << target;
      pnt_recorder_destroy(rec_simd);
      pnt_recorder_destroy(rec_scalar);
      pnt_grid_destroy(grid);
    }
  }
  pnt_simd_force_target(nullptr);
  EXPECT_GE(tested, 2);
}

TEST(SimdNanoVdbErrors, NotANanoVdbGridIsAStatus) {
  const NanoVdbSphere &sph = Sphere();
  pnt_grid *grid = sph.MakeGrid(4, 1.0f, false);
  pnt_simd_tracker tr;
  pnt_simd_tracker_init(&tr, grid, nullptr);
  alignas(32) static unsigned char junk[4096] = {1, 2, 3};
  tr.nanovdb_grid = junk;
  pnt_rng rng;
  pnt_rng_init(&rng, 1, 0, 0, 0);
  pnt_ray_batch rays{kOrigin, kDir, nullptr, nullptr, 1};
  float out = -1;
  EXPECT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays, &rng, &out),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pnt_last_error_message()).find("NanoVDB"), std::string::npos);
  tr.nanovdb_grid = static_cast<const unsigned char *>(sph.data()) + 4; // misaligned
  EXPECT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays, &rng, &out),
            PNT_ERROR_INVALID_ARGUMENT);
  tr.nanovdb_grid = nullptr; // and no medium either
  EXPECT_EQ(pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays, &rng, &out),
            PNT_ERROR_INVALID_ARGUMENT);
  pnt_grid_destroy(grid);
}

}  // namespace
