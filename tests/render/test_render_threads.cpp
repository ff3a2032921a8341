// SPDX-License-Identifier: Apache-2.0
// Thread-count independence: bit-identical images and grids for 1, 2 and 3
// threads (one recorder per thread, merge at the pass boundary), with and
// without discovery probes.
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cstring>

using namespace pntr;
using namespace pntr_test;

TEST(RenderThreads, BitIdenticalForAnyThreadCount) {
  Scene s = box_scene(14, 11, 0.5f, true);
  for (float probe_rate : {0.0f, 2.0f}) {
  std::vector<float> ref;
  std::vector<float> ref_grid;
  for (int threads : {1, 2, 3}) {
    RenderSettings rs;
    rs.mode = MajorantMode::Progressive;
    rs.grid_res = 8;
    rs.threads = threads;
    rs.seed = 3;
    rs.probe_rate = probe_rate;  // probes: per-ray streams, recorded like tentative points
    rs.free_flight = PNT_FREE_FLIGHT_WEIGHTED_DELTA;
    Renderer r;
    ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
    EXPECT_EQ(r.thread_count(), threads);
    std::string err;
    for (int p = 0; p < 5; ++p) ASSERT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
    std::vector<float> img;
    r.image(&img);
    const float *g = pnt_grid_majorants(r.grid());
    std::vector<float> grid(g, g + pnt_grid_cell_count(r.grid()));
    if (ref.empty()) {
      ref = img;
      ref_grid = grid;
    } else {
      EXPECT_EQ(std::memcmp(ref.data(), img.data(), img.size() * sizeof(float)), 0) << threads;
      EXPECT_EQ(ref_grid, grid) << threads;
    }
  }
  }
}
