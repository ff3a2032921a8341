// SPDX-License-Identifier: Apache-2.0
// A renderer-owned density in OpenCL C (tests/opencl/user_ramp.cl) through
// the OpenCL tracker: every estimator gives the scalar tracker's estimates
// with the same density (tests/simd/user_density.c), is unbiased against
// the exact transmittance, progressive discovery works on the device, the
// program is built once per source, and a build error is a status + log.
#include <gtest/gtest.h>

#include "cl_test_env.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pnt/pnt_opencl.h"
#include "sample_moments.h"
#include "tracker_test_rays.h"
#include "user_density.h"

namespace {


std::string ReadSource() {
  std::ifstream in(PNT_TEST_USER_RAMP_CL);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The ramp on the device: params = {base, slope}.
struct DeviceRamp {
  user_ramp ramp{0.5f, 1.5f, 0, 0};
  std::string source = ReadSource();
  pnt_cl_medium *dev = nullptr;
  DeviceRamp() {
    const float params[2] = {ramp.base, ramp.slope};
    pnt_cl_density_source src{source.c_str(), nullptr, params, sizeof params, nullptr, 0};
    EXPECT_EQ(pnt_cl_medium_create_source(g_ctx, &src, &dev), PNT_OK)
        << pnt_last_error_message() << "\n" << pnt_cl_context_build_log(g_ctx);
  }
  ~DeviceRamp() { pnt_cl_medium_destroy(dev); }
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

void SetOracle(pnt_grid *g, const user_ramp &ramp, float factor) {
  std::vector<float> m(pnt_grid_cell_count(g));
  for (uint32_t c = 0; c < m.size(); ++c) {
    float lo[3], hi[3];
    pnt_grid_cell_bounds(g, c, lo, hi);
    m[c] = factor * user_ramp_box_max(&ramp, lo, hi);
  }
  ASSERT_EQ(pnt_grid_set_majorants(g, m.data(), m.size()), PNT_OK);
}

std::vector<float> Device(pnt_cl_recorder *rec, const pnt_cl_medium *dev,
                          pnt_transmittance_estimator est, pnt_majorant_mode mode,
                          TestRays *rays) {
  pnt_cl_trace_desc desc;
  pnt_cl_trace_desc_init(&desc);
  desc.estimator = est;
  desc.mode = mode;
  std::vector<float> out(rays->n);
  EXPECT_EQ(pnt_cl_estimate_transmittance(rec, dev, &desc, rays->o.data(), rays->d.data(),
                                          nullptr, nullptr, rays->n, rays->rngs.data(),
                                          out.data()), PNT_OK)
      << pnt_last_error_message();
  return out;
}

TEST(ClUserDensity, SameEstimatesAsScalar) {
  DeviceRamp ramp;
  ASSERT_TRUE(ramp.dev);
  for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
    const auto est = (pnt_transmittance_estimator)e;
    pnt_grid *grid = MakeGrid(8, 0.01f);
    SetOracle(grid, ramp.ramp, 0.8f); // bounds only some cells: clamps
    pnt_cl_recorder *rec = nullptr;
    ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &rec), PNT_OK);
    TestRays rays = TestRays::Assorted(2000, 0, 0, 0.6f, true);
    pnt_tracker tr;
    pnt_tracker_init(&tr, grid, user_ramp_density, &ramp.ramp);
    tr.mode = PNT_MAJORANT_CLAMPED;
    const TestRays start = rays;
    const std::vector<float> device = Device(rec, ramp.dev, est, PNT_MAJORANT_PROGRESSIVE, &rays);
    const SameAsScalar cmp = CompareWithScalar(&tr, est, start, device, rays.rngs);
    EXPECT_GE(cmp.same, rays.n * 97 / 100) << pnt_estimator_name(est);
    EXPECT_GE(cmp.same_rng, rays.n * 97 / 100) << pnt_estimator_name(est);
    pnt_recorder_counts c;
    pnt_cl_recorder_get_counts(rec, &c);
    EXPECT_NEAR((double)c.evaluations / (double)tr.counts.evaluations, 1.0, 0.01);
    EXPECT_GT(c.clamps, 0u);
    pnt_cl_recorder_destroy(rec);
    pnt_grid_destroy(grid);
  }
}

TEST(ClUserDensity, UnbiasedAgainstExactTransmittance) {
  DeviceRamp ramp;
  ASSERT_TRUE(ramp.dev);
  const float o[3] = {-0.2f, 0.13f, 0.31f};
  float d[3] = {1.0f, 0.52f, 0.27f};
  const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (float &x : d) x /= len;
  const double T = std::exp(-user_ramp_optical_depth(&ramp.ramp, o, d, 0.0, INFINITY));
  pnt_grid *grid = MakeGrid(6, 1.0f);
  SetOracle(grid, ramp.ramp, 1.0f);
  pnt_cl_recorder *rec = nullptr;
  ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &rec), PNT_OK);
  for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
    TestRays rays = TestRays::Copies(20000, o, d, 40 + (uint64_t)e);
    const Moments s = Stats(Device(rec, ramp.dev, (pnt_transmittance_estimator)e,
                                   PNT_MAJORANT_FIXED, &rays));
    EXPECT_LT(std::fabs(s.mean - T), 4 * s.se + 1e-6) << "estimator " << e;
  }
  pnt_recorder_counts c;
  pnt_cl_recorder_get_counts(rec, &c);
  EXPECT_EQ(c.clamps, 0u);
  // Negative control: half the maximum, CLAMPED: measurably biased.
  pnt_cl_recorder_destroy(rec);
  SetOracle(grid, ramp.ramp, 0.5f);
  ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &rec), PNT_OK);
  TestRays rays = TestRays::Copies(20000, o, d, 91);
  const Moments c2 = Stats(Device(rec, ramp.dev, PNT_ESTIMATOR_RATIO, PNT_MAJORANT_CLAMPED, &rays));
  EXPECT_GT(std::fabs(c2.mean - T), 10 * c2.se);
  pnt_cl_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

TEST(ClUserDensity, ProgressiveDiscoveryOnTheDevice) {
  DeviceRamp ramp;
  ASSERT_TRUE(ramp.dev);
  pnt_grid *grid = MakeGrid(4, 0.01f);
  pnt_cl_recorder *rec = nullptr;
  ASSERT_EQ(pnt_cl_recorder_create(g_ctx, grid, &rec), PNT_OK);
  uint32_t raised_first = 0;
  for (uint32_t pass = 0; pass < 25; ++pass) {
    TestRays rays = TestRays::Assorted(20000, pass, pass, 0.6f, true);
    ASSERT_EQ(pnt_cl_recorder_begin_pass(rec), PNT_OK);
    Device(rec, ramp.dev, PNT_ESTIMATOR_RATIO, PNT_MAJORANT_PROGRESSIVE, &rays);
    pnt_pass_stats stats;
    ASSERT_EQ(pnt_cl_recorder_end_pass(rec, &stats), PNT_OK);
    if (pass == 0) raised_first = stats.cells_raised;
  }
  EXPECT_GT(raised_first, 0u);
  uint32_t far = 0, visited = 0;
  for (uint32_t c = 0; c < pnt_grid_cell_count(grid); ++c) {
    float lo[3], hi[3];
    pnt_grid_cell_bounds(grid, c, lo, hi);
    const float m = pnt_grid_majorant(grid, c);
    visited += m > 0.01f;
    far += m > 0.01f && m + 0.2f < user_ramp_box_max(&ramp.ramp, lo, hi);
  }
  EXPECT_GT(visited, pnt_grid_cell_count(grid) / 2);
  EXPECT_EQ(far, 0u);
  pnt_cl_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

TEST(ClUserDensity, BuiltOncePerSourceAndBuildErrorsAreStatuses) {
  DeviceRamp first;
  ASSERT_TRUE(first.dev);
  const unsigned builds = pnt_cl_context_build_count(g_ctx);
  DeviceRamp second; // same source: the cached program
  ASSERT_TRUE(second.dev);
  EXPECT_EQ(pnt_cl_context_build_count(g_ctx), builds);
  const char *bad = "float pnt_density(__global const uint *params, __global const float *data,"
                    " float3 p) { return undefined_name * 2.0f; }\n";
  pnt_cl_density_source src{bad, nullptr, nullptr, 0, nullptr, 0};
  pnt_cl_medium *m = nullptr;
  EXPECT_EQ(pnt_cl_medium_create_source(g_ctx, &src, &m), PNT_ERROR_CORRUPT_DATA);
  EXPECT_EQ(m, nullptr);
  EXPECT_NE(std::string(pnt_cl_context_build_log(g_ctx)).find("undefined_name"),
            std::string::npos) << pnt_cl_context_build_log(g_ctx);
  EXPECT_NE(std::string(pnt_last_error_message()).find("build"), std::string::npos);
  src.source = "";
  EXPECT_EQ(pnt_cl_medium_create_source(g_ctx, &src, &m), PNT_ERROR_INVALID_ARGUMENT);
  const float three[3] = {1, 2, 3};
  src = {first.source.c_str(), nullptr, three, 3, nullptr, 0};
  EXPECT_EQ(pnt_cl_medium_create_source(g_ctx, &src, &m), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_cl_medium_create_source(g_ctx, nullptr, &m), PNT_ERROR_INVALID_ARGUMENT);
}

}  // namespace
