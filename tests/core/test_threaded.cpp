// SPDX-License-Identifier: Apache-2.0
// Recorders used from 1, 2 and 8 threads at once, then merged: the raised
// majorants are identical whatever the thread count (run under TSan too).
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "test_helpers.h"

namespace {
std::vector<float> run_pass(int threads, uint32_t samples_per_item) {
  GridPtr g = make_grid(make_desc(32, 32, 32));
  std::vector<RecorderPtr> owned;
  std::vector<pnt_recorder *> recs;
  for (int i = 0; i < threads; ++i) {
    owned.push_back(make_recorder(g.get()));
    recs.push_back(owned.back().get());
  }
  const int items = 64;  // work items split across threads
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      pnt_recorder *r = recs[t];
      for (int item = t; item < items; item += threads) {
        TestRng rng(1000 + item);  // seeded by work item, not by thread
        for (uint32_t s = 0; s < samples_per_item; ++s) {
          float o[3] = {rng.uniform(0.0f, 1.0f), rng.uniform(0.0f, 1.0f), -0.1f};
          float d[3] = {rng.uniform(-0.2f, 0.2f), rng.uniform(-0.2f, 0.2f), 1.0f};
          pnt_segment_iterator it;
          pnt_segment seg;
          pnt_segment_iterator_init(&it, g.get(), o, d, 0.0f, 2.0f);
          while (pnt_segment_iterator_next(&it, &seg)) {
            const float t_mid = 0.5f * (seg.t0 + seg.t1);
            const float density = 3.0f * (o[0] + t_mid * d[0]) * rng.uniform(0.0f, 1.0f);
            pnt_clamp(r, seg.cell, density);
          }
        }
      }
    });
  }
  for (auto &th : pool) th.join();
  pnt_pass_stats s;
  EXPECT_EQ(PNT_OK, pnt_grid_end_pass(g.get(), recs.data(), recs.size(), &s));
  EXPECT_GT(s.cells_raised, 100u);
  const float *m = pnt_grid_majorants(g.get());
  return std::vector<float>(m, m + pnt_grid_cell_count(g.get()));
}
}  // namespace

TEST(Threaded, MergeIsIndependentOfThreadCount) {
  const std::vector<float> one = run_pass(1, 200);
  EXPECT_EQ(one, run_pass(2, 200));
  EXPECT_EQ(one, run_pass(8, 200));
}
