// SPDX-License-Identifier: Apache-2.0
// pnt-render's path tracer against images made before its restructuring
// (issue 19: one bounce loop over a batch tracker, lane refill). The
// reference holds, per tracker and 8x8 tile, the mean over 12 passes and
// its standard error from the spread of the passes (oracle majorants: the
// passes are independent), recorded by the pnt-render of main before the
// change (tests/render/reference/tiles_oracle.txt; PNT_RECORD_TILE_REFERENCE
// = FILE writes it anew). Every tile of a render now must lie within 3
// combined standard errors of it; a 50% denser medium must not (the
// negative control: the check tells a biased image apart).
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

using namespace pntr;
using namespace pntr_test;

namespace {

constexpr int kW = 32, kH = 16, kPasses = 12;

struct Tile {
  double mean = 0, se = 0;
};

// Tile means (green channel) over kPasses passes of the cloud (medium 5)
// at density scale k, oracle majorants.
std::vector<Tile> RenderTiles(TrackerBackend backend, float k) {
  const Scene s = box_scene(kW, kH, 0.5f, true);
  RenderSettings rs;
  rs.mode = MajorantMode::Oracle;
  rs.grid_res = 8;
  rs.threads = 1;
  rs.seed = 17;
  rs.spp = 4;
  rs.tracker = backend;
  Renderer r;
  EXPECT_TRUE(setup(r, s, analytic(5, k, Rgb(0.3f), 0.3f, s), rs));
  std::vector<double> sum((kW / 8) * (kH / 8), 0.0), sum2(sum.size(), 0.0);
  for (int p = 0; p < kPasses; ++p) {
    EXPECT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
    std::vector<double> m(sum.size(), 0.0);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        m[size_t((y / 8) * (kW / 8) + x / 8)] += r.last_pass()[3 * size_t(y * kW + x) + 1] / 64.0;
    for (size_t t = 0; t < m.size(); ++t) sum[t] += m[t], sum2[t] += m[t] * m[t];
  }
  std::vector<Tile> tiles(sum.size());
  for (size_t t = 0; t < tiles.size(); ++t) {
    const double n = kPasses, mean = sum[t] / n;
    tiles[t].mean = mean;
    tiles[t].se = std::sqrt(std::max(0.0, sum2[t] / n - mean * mean) / (n - 1));
  }
  return tiles;
}

std::map<std::string, std::vector<Tile>> LoadReference() {
  std::map<std::string, std::vector<Tile>> ref;
  std::ifstream in(std::string(PNT_SOURCE_DIR) + "/tests/render/reference/tiles_oracle.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string tracker;
    Tile t;
    size_t index;
    if (ss >> tracker >> index >> t.mean >> t.se) ref[tracker].push_back(t);
  }
  return ref;
}

int TilesApart(const std::vector<Tile> &a, const std::vector<Tile> &b) {
  int apart = 0;
  for (size_t t = 0; t < a.size() && t < b.size(); ++t)
    apart += std::fabs(a[t].mean - b[t].mean) > 3 * std::hypot(a[t].se, b[t].se) + 1e-6;
  return apart;
}

}  // namespace

TEST(RenderReference, TilesWithin3SEOfTheImagesMadeBefore) {
  const std::pair<const char *, TrackerBackend> trackers[] = {{"scalar", TrackerBackend::Scalar},
                                                              {"simd", TrackerBackend::Simd}};
  if (const char *path = std::getenv("PNT_RECORD_TILE_REFERENCE")) {
    std::ofstream out(path);
    out << "# tracker tile mean se (tests/render/test_render_reference.cpp)\n";
    out.precision(9);
    for (const auto &tr : trackers) {
      const std::vector<Tile> tiles = RenderTiles(tr.second, 3.0f);
      for (size_t t = 0; t < tiles.size(); ++t)
        out << tr.first << " " << t << " " << tiles[t].mean << " " << tiles[t].se << "\n";
    }
    GTEST_SKIP() << "recorded " << path;
  }
  const auto ref = LoadReference();
  ASSERT_EQ(ref.size(), 2u) << "tests/render/reference/tiles_oracle.txt missing or malformed";
  for (const auto &tr : trackers) {
    ASSERT_EQ(ref.at(tr.first).size(), size_t((kW / 8) * (kH / 8)));
    EXPECT_EQ(TilesApart(RenderTiles(tr.second, 3.0f), ref.at(tr.first)), 0) << tr.first;
  }
  // the other tracker's reference too: one path tracer, either tracker
  EXPECT_EQ(TilesApart(RenderTiles(TrackerBackend::Scalar, 3.0f), ref.at("simd")), 0);
  // Negative control: a 50% denser medium is told apart.
  EXPECT_GT(TilesApart(RenderTiles(TrackerBackend::Simd, 4.5f), ref.at("simd")), 0);
}
