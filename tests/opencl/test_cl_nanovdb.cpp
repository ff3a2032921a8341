// SPDX-License-Identifier: Apache-2.0
// The OpenCL tracker on a NanoVDB grid (PNanoVDB.h on the device): unbiased
// against the exact optical depth of the interpolated fog sphere, the same
// streams, results and recorded maxima as the scalar tracker on
// pnt_vdb_density (adapters/vdb), bad grids as a status.
#include <gtest/gtest.h>

#include "cl_test_env.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "nanovdb_test_volume.h"
#include "pnt/pnt_opencl.h"

namespace {

using pnt_test::NanoVdbSphere;


const NanoVdbSphere &Sphere() {
  static NanoVdbSphere s;
  return s;
}

// The device copy of the sphere, made once.
pnt_cl_medium *DeviceSphere() {
  static pnt_cl_medium *m = nullptr;
  if (!m) {
    EXPECT_EQ(pnt_cl_medium_create_nanovdb(g_ctx, Sphere().data(), Sphere().handle.size(), &m),
              PNT_OK) << pnt_last_error_message();
  }
  return m;
}

const float kOrigin[3] = {-1.6f, -0.5f, -0.3f};
const float kDir[3] = {1.0f, 0.35f, 0.2f};

class ClNanoVdbUnbiased : public ::testing::TestWithParam<int> {};

TEST_P(ClNanoVdbUnbiased, OracleGridGivesTheExactTransmittance) {
  ASSERT_TRUE(pnt_cl_has_nanovdb());
  const auto est = (pnt_transmittance_estimator)GetParam();
  const NanoVdbSphere &sph = Sphere();
  ASSERT_NE(sph.volume, nullptr) << sph.error;
  pnt_cl_medium *dev = DeviceSphere();
  ASSERT_NE(dev, nullptr);
  pnt_grid *grid = sph.MakeGrid(16, 1.0f, true);
  const double T = std::exp(-sph.OpticalDepth(kOrigin, kDir));
  pnt_cl_recorder *rec = nullptr;
  ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &rec), PNT_OK);
  const size_t n = 20000;
  std::vector<float> o, d, out(n);
  std::vector<pnt_rng> rngs(n);
  for (size_t i = 0; i < n; ++i) {
    o.insert(o.end(), kOrigin, kOrigin + 3);
    d.insert(d.end(), kDir, kDir + 3);
    pnt_rng_init(&rngs[i], 31 + GetParam(), (uint32_t)i, 0, 0);
  }
  pnt_cl_trace_desc desc;
  pnt_cl_trace_desc_init(&desc);
  desc.estimator = est;
  ASSERT_EQ(pnt_cl_estimate_transmittance(rec, dev, &desc, o.data(), d.data(), nullptr, nullptr,
                                          n, rngs.data(), out.data()), PNT_OK)
      << pnt_last_error_message() << "\n" << pnt_cl_context_build_log(g_ctx);
  double s = 0, s2 = 0;
  for (float v : out) {
    s += v;
    s2 += (double)v * v;
  }
  const double mean = s / n, se = std::sqrt(std::max(0.0, s2 / n - mean * mean) / (n - 1));
  EXPECT_LT(std::fabs(mean - T), 4 * se + 1e-6)
      << pnt_estimator_name(est) << ": mean " << mean << " T " << T << " se " << se;
  pnt_recorder_counts counts;
  pnt_cl_recorder_get_counts(rec, &counts);
  EXPECT_GT(counts.evaluations, n);
  EXPECT_EQ(counts.clamps, 0u) << "the oracle grid must bound the grid's density";
  pnt_cl_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

INSTANTIATE_TEST_SUITE_P(AllEstimators, ClNanoVdbUnbiased, ::testing::Range(0, PNT_ESTIMATOR_COUNT));

// Same streams as the scalar tracker on pnt_vdb_density, PROGRESSIVE
// against a non-bounding grid: estimates, draws, counts and the recorded
// per-cell maxima agree (but for float rounding flips).
TEST(ClNanoVdbVsScalar, SameStreamsSameEstimatesAndRecords) {
  const NanoVdbSphere &sph = Sphere();
  ASSERT_NE(sph.volume, nullptr) << sph.error;
  pnt_cl_medium *dev_medium = DeviceSphere();
  ASSERT_NE(dev_medium, nullptr);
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
  for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
    const auto est = (pnt_transmittance_estimator)e;
    pnt_grid *grid = sph.MakeGrid(12, 0.01f, false);
    std::vector<float> maj(pnt_grid_cell_count(grid));
    for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.2f + 0.3f * (float)(c % 7);
    ASSERT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
    std::vector<pnt_rng> rngs(n), rngs2(n);
    for (size_t i = 0; i < n; ++i) {
      pnt_rng_init(&rngs[i], 4321, (uint32_t)i, 0, 0);
      rngs2[i] = rngs[i];
    }
    pnt_cl_recorder *dev = nullptr;
    ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &dev), PNT_OK);
    pnt_cl_trace_desc desc;
    pnt_cl_trace_desc_init(&desc);
    desc.estimator = est;
    desc.mode = PNT_MAJORANT_PROGRESSIVE;
    std::vector<float> cl(n), scalar(n);
    ASSERT_EQ(pnt_cl_estimate_transmittance(dev, dev_medium, &desc, o.data(), d.data(), nullptr,
                                            nullptr, n, rngs.data(), cl.data()), PNT_OK)
        << pnt_last_error_message();
    pnt_recorder *rec = nullptr;
    ASSERT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
    pnt_tracker tr;
    pnt_tracker_init(&tr, grid, pnt_test::VdbDensityFn, sph.volume);
    tr.mode = PNT_MAJORANT_PROGRESSIVE;
    tr.recorder = rec;
    size_t same = 0, same_rng = 0;
    for (size_t i = 0; i < n; ++i) {
      ASSERT_EQ(pnt_estimate_transmittance(&tr, est, &o[3 * i], &d[3 * i], 0.0f, INFINITY,
                                           &rngs2[i], &scalar[i]), PNT_OK);
      same += std::fabs(cl[i] - scalar[i]) <= 1e-4f * (1.0f + std::fabs(scalar[i]));
      same_rng += rngs[i].counter == rngs2[i].counter;
    }
    pnt_recorder_counts dc, cc;
    pnt_cl_recorder_get_counts(dev, &dc);
    pnt_recorder_get_counts(rec, &cc);
    if (std::getenv("PNT_TEST_VERBOSE"))
      std::printf("%s: same %zu same_rng %zu evals %llu/%llu clamps %llu/%llu\n",
                  pnt_estimator_name(est), same, same_rng, (unsigned long long)dc.evaluations,
                  (unsigned long long)cc.evaluations, (unsigned long long)dc.clamps,
                  (unsigned long long)cc.clamps);
    EXPECT_GE(same, n * 97 / 100) << pnt_estimator_name(est);
    EXPECT_GE(same_rng, n * 97 / 100) << pnt_estimator_name(est);
    EXPECT_NEAR((double)dc.evaluations, (double)cc.evaluations, 0.01 * (double)cc.evaluations);
    EXPECT_GT(cc.clamps, 0u) << "the grid must not bound (clamps exercised)";
    EXPECT_NEAR((double)dc.clamps, (double)cc.clamps, 0.03 * (double)cc.clamps + 5);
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

TEST(ClNanoVdbErrors, NotANanoVdbGridIsAStatus) {
  alignas(32) static unsigned char junk[4096] = {1, 2, 3};
  pnt_cl_medium *m = nullptr;
  EXPECT_EQ(pnt_cl_medium_create_nanovdb(g_ctx, junk, sizeof junk, &m),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(m, nullptr);
  EXPECT_NE(std::string(pnt_last_error_message()).find("NanoVDB"), std::string::npos);
  EXPECT_EQ(pnt_cl_medium_create_nanovdb(g_ctx, Sphere().data(), 64, &m),
            PNT_ERROR_INVALID_ARGUMENT); // truncated
  EXPECT_EQ(pnt_cl_medium_create_nanovdb(g_ctx, nullptr, 0, &m), PNT_ERROR_INVALID_ARGUMENT);
}

}  // namespace
