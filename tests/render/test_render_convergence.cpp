// SPDX-License-Identifier: Apache-2.0
// Progressive majorants from 0.01 converge to the oracle render: per-tile
// means within their standard errors (a slow statistical test: nosan).
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace pntr;
using namespace pntr_test;

namespace {

// Per-tile means of each pass, for T tiles of 4x4 pixels.
struct TileStats {
  std::vector<double> mean, se;
};

TileStats tile_stats(MajorantMode mode, int passes, uint64_t seed, int spp, uint32_t res,
                     float probe_rate = 0.0f) {
  const int W = 16, H = 16, TS = 4, NT = (W / TS) * (H / TS);
  Scene s = box_scene(W, H, 0.5f, true);
  auto m = analytic(2, 3.0f, Rgb(0.9f, 0.8f, 0.7f), 0.3f, s);
  RenderSettings rs;
  rs.mode = mode;
  rs.initial = 0.01f;
  rs.delta = 0.2f;
  rs.grid_res = res;
  rs.spp = spp;
  rs.threads = 1;
  rs.probe_rate = probe_rate;
  rs.seed = seed;
  Renderer r;
  TileStats out;
  out.mean.assign(NT, 0);
  out.se.assign(NT, 0);
  if (!setup(r, s, std::move(m), rs)) return out;
  std::vector<double> sum(NT, 0), sum2(NT, 0);
  std::string err;
  for (int p = 0; p < passes; ++p) {
    EXPECT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
    const std::vector<float> &img = r.last_pass();
    std::vector<double> t(NT, 0);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float *px = &img[3 * size_t(y * W + x)];
        t[size_t((y / TS) * (W / TS) + x / TS)] += (px[0] + px[1] + px[2]) / (3.0 * TS * TS);
      }
    for (int i = 0; i < NT; ++i) { sum[i] += t[i]; sum2[i] += t[i] * t[i]; }
  }
  for (int i = 0; i < NT; ++i) {
    double mu = sum[i] / passes;
    double var = std::max(0.0, sum2[i] / passes - mu * mu) * passes / (passes - 1.0);
    out.mean[i] = mu;
    out.se[i] = std::sqrt(var / passes);
  }
  return out;
}

// The largest |mean_a - mean_b| over the tiles, in combined standard errors.
double worst_se(const TileStats &a, const TileStats &b) {
  double worst = 0;
  for (size_t i = 0; i < a.mean.size(); ++i) {
    double se = std::sqrt(a.se[i] * a.se[i] + b.se[i] * b.se[i]);
    EXPECT_GT(se, 0);
    if (se > 0) worst = std::max(worst, std::fabs(a.mean[i] - b.mean[i]) / se);
  }
  return worst;
}

}  // namespace

TEST(Render, ProgressiveFromOneHundredthConvergesToOracle) {
  // 4 spp per pass over a 4^3 grid: on a 16x16 image a finer grid or one
  // path per pixel discovers the majorants too slowly for a fast test (at
  // 8^3 and 1 spp the average is still ~9 SE off after 2400 passes).
  const int P = 400, spp = 4;
  const uint32_t res = 4;
  TileStats o = tile_stats(MajorantMode::Oracle, P, 11, spp, res);
  TileStats p = tile_stats(MajorantMode::Progressive, P, 12, spp, res);
  TileStats f = tile_stats(MajorantMode::Fixed, P, 13, spp, res);  // negative control
  double worst = 0, worst_fixed = 0;
  for (size_t i = 0; i < o.mean.size(); ++i) {
    double se = std::sqrt(o.se[i] * o.se[i] + p.se[i] * p.se[i]);
    ASSERT_GT(se, 0);
    worst = std::max(worst, std::fabs(o.mean[i] - p.mean[i]) / se);
    double sef = std::sqrt(o.se[i] * o.se[i] + f.se[i] * f.se[i]);
    worst_fixed = std::max(worst_fixed, std::fabs(o.mean[i] - f.mean[i]) / sef);
  }
  EXPECT_LT(worst, 4.0) << "a tile of the progressive render is off by " << worst << " SE";
  EXPECT_GT(worst_fixed, 8.0) << "the check cannot tell a biased (fixed) render";
}


TEST(Render, ProgressiveWithProbesConvergesOnFinerGridAtOneSpp) {
  // The setup the test above avoids: 8^3 cells and one path per pixel, where
  // without probes the average is still ~9 SE off after 2400 passes. With
  // discovery probes (recorded-only evaluations; every pass stays an exact
  // estimator of its clamped grid) the excess is found in a few passes.
  const int P = 1600, spp = 1;
  const uint32_t res = 8;
  TileStats o = tile_stats(MajorantMode::Oracle, P, 21, spp, res);
  TileStats p = tile_stats(MajorantMode::Progressive, P, 22, spp, res, 1.0f);
  TileStats n = tile_stats(MajorantMode::Progressive, P, 22, spp, res, 0.0f);  // for the record
  TileStats f = tile_stats(MajorantMode::Fixed, P, 23, spp, res);  // negative control
  double worst = worst_se(o, p), worst_noprobe = worst_se(o, n), worst_fixed = worst_se(o, f);
  std::printf("8^3, 1 spp, %d passes: worst tile %.2f SE with probes (rate 1), %.2f SE without, "
              "%.2f SE fixed\n", P, worst, worst_noprobe, worst_fixed);
  EXPECT_LT(worst, 4.0) << "a tile of the progressive+probes render is off by " << worst << " SE";
  EXPECT_GT(worst_fixed, 8.0) << "the check cannot tell a biased (fixed) render";
}
