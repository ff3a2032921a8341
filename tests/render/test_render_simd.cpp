// SPDX-License-Identifier: Apache-2.0
// pnt-render's SIMD fast path (render_simd.cpp) against the scalar path:
// the same random streams, so most pixels of every pass agree to float
// rounding (progressive and oracle mode), and with fixed (oracle) majorants
// every 8x8 tile's mean agrees within 3 standard errors estimated from the
// passes (a 50% denser medium must fail that check: the negative control);
// bit-identical for any thread
// count; the summary's backend name; weighted delta falls back to scalar.
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace pntr;
using namespace pntr_test;

namespace {

RenderSettings Settings(TrackerBackend backend, int threads) {
  RenderSettings rs;
  rs.mode = MajorantMode::Progressive;
  rs.grid_res = 8;
  rs.threads = threads;
  rs.seed = 17;
  rs.spp = 4;
  rs.tracker = backend;
  return rs;
}

// Renders `passes` passes of the cloud (medium 5, vectorised density) or the
// Gaussians (2); returns each pass's image (green channel) back to back.
std::vector<float> Render(const Scene &s, uint32_t medium, float k, const RenderSettings &rs,
                          int passes, std::string *backend = nullptr) {
  Renderer r;
  // Albedo 0.3: the image depends on the density (mostly transmittance).
  EXPECT_TRUE(setup(r, s, analytic(medium, k, Rgb(0.3f), 0.3f, s), rs));
  std::string err;
  std::vector<float> out;
  for (int p = 0; p < passes; ++p) {
    EXPECT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
    for (size_t i = 0; i < r.last_pass().size(); i += 3) out.push_back(r.last_pass()[i + 1]);
  }
  if (backend) *backend = r.tracker_backend();
  return out;
}


}  // namespace

TEST(RenderSimd, SameImageAsScalarPerTile) {
  const Scene s = box_scene(24, 16, 0.5f, true);
  const int passes = 8;
  for (uint32_t medium : {5u, 2u}) {
    for (MajorantMode mode : {MajorantMode::Progressive, MajorantMode::Oracle}) {
      RenderSettings simd_rs = Settings(TrackerBackend::Simd, 1);
      RenderSettings scalar_rs = Settings(TrackerBackend::Scalar, 1);
      simd_rs.mode = scalar_rs.mode = mode;
      std::string backend;
      const std::vector<float> simd = Render(s, medium, 3.0f, simd_rs, passes, &backend);
      EXPECT_EQ(backend.rfind("simd-", 0), 0u) << backend;
      const std::vector<float> scalar = Render(s, medium, 3.0f, scalar_rs, passes, &backend);
      EXPECT_EQ(backend, "scalar");
      size_t close = 0;
      for (size_t i = 0; i < simd.size(); ++i)
        close += std::fabs(simd[i] - scalar[i]) <= 1e-4f * (1.0f + std::fabs(scalar[i]));
      EXPECT_GE(close, simd.size() * 9 / 10) << "medium " << medium << ": same streams";
      if (mode != MajorantMode::Oracle) continue;
      EXPECT_EQ(TilesApart(simd, scalar, s.width, s.height, passes), 0) << "medium " << medium;
      // Negative control: a 50% denser medium on the scalar path is told apart.
      const std::vector<float> denser = Render(s, medium, 4.5f, scalar_rs, passes);
      EXPECT_GT(TilesApart(simd, denser, s.width, s.height, passes), 0) << "medium " << medium;
    }
  }
}

TEST(RenderSimd, BitIdenticalForAnyThreadCount) {
  const Scene s = box_scene(14, 11, 0.5f, true);
  const std::vector<float> one = Render(s, 5, 3.0f, Settings(TrackerBackend::Simd, 1), 3);
  for (int threads : {2, 3}) {
    const std::vector<float> many = Render(s, 5, 3.0f, Settings(TrackerBackend::Simd, threads), 3);
    ASSERT_EQ(one.size(), many.size());
    EXPECT_EQ(std::memcmp(one.data(), many.data(), one.size() * sizeof(float)), 0) << threads;
  }
}

TEST(RenderSimd, FixedWeightedDeltaFallsBackToScalarWithAWarning) {
  const Scene s = box_scene(8, 6, 0.5f, false);
  RenderSettings rs = Settings(TrackerBackend::Simd, 1);
  rs.free_flight = PNT_FREE_FLIGHT_WEIGHTED_DELTA;
  {  // progressive: clamped densities, weighted delta is delta: SIMD
    Renderer p;
    ASSERT_TRUE(setup(p, s, analytic(5, 3.0f, Rgb(0.9f), 0.3f, s), rs));
    EXPECT_EQ(p.tracker_backend().rfind("simd-", 0), 0u);
  }
  rs.mode = MajorantMode::Oracle;  // fixed majorants: weighted delta differs
  Renderer r;
  ASSERT_TRUE(setup(r, s, analytic(5, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  EXPECT_EQ(r.tracker_backend(), "scalar");
  bool warned = false;
  for (const std::string &w : r.warnings()) warned |= w.find("weighted-delta") != std::string::npos;
  EXPECT_TRUE(warned);
  rs.tracker = TrackerBackend::OpenCl;
  Renderer c;
  std::string err;
  EXPECT_NE(PNT_OK, c.setup_with_medium(s, analytic(5, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  err = pnt_last_error_message();
  EXPECT_NE(err.find("opencl"), std::string::npos) << err;
}

// The bias indicator on the SIMD path (the per-ray lengths of the SIMD
// tracker): the pass's value and the per-pixel AOV agree with the scalar
// path (same streams, so nearly the same walks and the same grids), it is
// 1 on pass 1 of a fresh grid (no discovery: every cell initial) and falls
// as the grid learns. A SIMD path that did not report its walks would read
// 0 here.
TEST(RenderSimd, BiasIndicatorMatchesScalar) {
  const Scene s = box_scene(24, 16, 0.5f, true);
  const int passes = 6;
  std::vector<double> pass_value[2];
  std::vector<float> aov[2];
  for (int b = 0; b < 2; ++b) {
    RenderSettings rs = Settings(b ? TrackerBackend::Simd : TrackerBackend::Scalar, 1);
    rs.discovery = false;
    Renderer r;
    ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.3f), 0.3f, s), rs));
    std::string err;
    for (int p = 0; p < passes; ++p) {
      PassReport rep;
      ASSERT_EQ(PNT_OK, r.render_pass(&rep, nullptr)) << pnt_last_error_message();
      pass_value[b].push_back(rep.initial_path_fraction);
      if (p == 1) r.aov_initial_path_last(&aov[b]);
    }
    EXPECT_EQ(r.tracker_backend().rfind("simd-", 0) == 0, b == 1) << r.tracker_backend();
  }
  for (int p = 0; p < passes; ++p) {
    EXPECT_NEAR(pass_value[1][size_t(p)], pass_value[0][size_t(p)], 0.02) << "pass " << p;
    if (std::getenv("PNT_TEST_VERBOSE"))
      std::printf("pass %d: indicator scalar %.4f simd %.4f\n", p + 1, pass_value[0][size_t(p)],
                  pass_value[1][size_t(p)]);
  }
  EXPECT_NEAR(pass_value[1][0], 1.0, 1e-9) << "fresh grid: the whole path is initial";
  EXPECT_LT(pass_value[1].back(), 0.5 * pass_value[1][0]) << "the grid learns";
  ASSERT_EQ(aov[0].size(), aov[1].size());
  size_t close = 0, varied = 0;
  for (size_t i = 0; i < aov[1].size(); ++i) {
    close += std::fabs(aov[1][i] - aov[0][i]) <= 1e-3f;
    varied += i > 0 && aov[1][i] != aov[1][0];
  }
  EXPECT_GE(close, aov[1].size() * 9 / 10) << "per pixel, not per batch";
  EXPECT_GT(varied, aov[1].size() / 4);
}
