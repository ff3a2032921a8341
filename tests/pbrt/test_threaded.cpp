// SPDX-License-Identifier: Apache-2.0
// ThreadRecorders under several threads (run under TSan by the test script):
// each thread gets its own recorder without managing it, a persistent pool
// (like pbrt's ParallelFor workers) reuses them across passes, and the merged
// grid does not depend on the number of threads.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <random>
#include <set>
#include <thread>
#include <vector>

using namespace pnt_test;

namespace {

// A persistent worker pool: Run(f) calls f(worker) on every worker and
// returns when all are done (a join edge, like pbrt's ParallelFor).
class Pool {
 public:
  explicit Pool(int n) {
    for (int i = 0; i < n; ++i) threads_.emplace_back([this, i] { Loop(i); });
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
      ++generation_;
    }
    cv_.notify_all();
    for (auto &t : threads_) t.join();
  }
  void Run(std::function<void(int)> f) {
    std::unique_lock<std::mutex> lock(m_);
    task_ = std::move(f);
    remaining_ = int(threads_.size());
    ++generation_;
    cv_.notify_all();
    done_.wait(lock, [this] { return remaining_ == 0; });
  }

 private:
  void Loop(int i) {
    uint64_t seen = 0;
    while (true) {
      std::function<void(int)> f;
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
        f = task_;
      }
      f(i);
      std::lock_guard<std::mutex> lock(m_);
      if (--remaining_ == 0) done_.notify_all();
    }
  }
  std::vector<std::thread> threads_;
  std::mutex m_;
  std::condition_variable cv_, done_;
  std::function<void(int)> task_;
  uint64_t generation_ = 0;
  int remaining_ = 0;
  bool stop_ = false;
};

// Densities of "work item" k: a fixed function, so any split over threads
// sees the same set of values.
float ItemDensity(int k) { return 0.05f * float((k * 7919) % 97); }
uint32_t ItemCell(int k) { return uint32_t((k * 31) % 64); }

// Runs `passes` passes of `items` clamps split over `threads` workers.
std::vector<float> Render(int threads, int passes, int items,
                          size_t *recorders_out, uint64_t *evaluations_out) {
  pnt::Grid grid;
  EXPECT_EQ(pnt::Grid::Create(UnitDesc(4, 0.01f), &grid), PNT_OK);
  pnt::ThreadRecorders recorders(grid.get());
  Pool pool(threads);
  uint64_t evaluations = 0;
  for (int p = 0; p < passes; ++p) {
    pool.Run([&](int worker) {
      pnt_recorder *rec = recorders.Local();
      ASSERT_NE(rec, nullptr);
      for (int k = worker; k < items; k += threads) {
        float c = pnt_clamp(rec, ItemCell(k), ItemDensity(k + p));
        ASSERT_LE(c, pnt_grid_majorant(grid.get(), ItemCell(k)));
        ASSERT_EQ(recorders.Local(), rec);  // stable per thread
      }
    });
    pnt_pass_stats stats;
    EXPECT_EQ(recorders.EndPass(grid.get(), &stats), PNT_OK);
    evaluations += stats.evaluations;
  }
  *recorders_out = recorders.size();
  *evaluations_out = evaluations;
  return std::vector<float>(grid.majorants(), grid.majorants() + grid.cell_count());
}

}  // namespace

TEST(PbrtThreadRecorders, OneRecorderPerThreadAndThreadCountIndependentMerge) {
  const int passes = 4, items = 20000;
  size_t r1, r4;
  uint64_t e1, e4;
  std::vector<float> one = Render(1, passes, items, &r1, &e1);
  std::vector<float> four = Render(4, passes, items, &r4, &e4);
  EXPECT_EQ(r1, 1u);
  EXPECT_EQ(r4, 4u);  // persistent workers reuse their recorder every pass
  EXPECT_EQ(e1, uint64_t(passes) * items);
  EXPECT_EQ(e4, e1);
  EXPECT_EQ(one, four);
  EXPECT_GT(*std::max_element(one.begin(), one.end()), 4.f);
}

TEST(PbrtThreadRecorders, FreshThreadsEachPassAndSeveralPools) {
  pnt::Grid a, b;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(2, 0.01f), &a), PNT_OK);
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(2, 0.01f), &b), PNT_OK);
  pnt::ThreadRecorders ra(a.get()), rb(b.get());
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<std::thread> threads;
    for (int t = 0; t < 3; ++t)
      threads.emplace_back([&, t] {
        pnt_clamp(ra.Local(), uint32_t(t), 1.f + float(t));
        pnt_clamp(rb.Local(), uint32_t(t + 4), 2.f);
        EXPECT_NE(ra.Local(), rb.Local());
      });
    for (auto &t : threads) t.join();
    pnt_pass_stats sa, sb;
    ASSERT_EQ(ra.EndPass(a.get(), &sa), PNT_OK);
    ASSERT_EQ(rb.EndPass(b.get(), &sb), PNT_OK);
    EXPECT_EQ(sa.evaluations, 3u);
    EXPECT_EQ(sb.evaluations, 3u);
  }
  EXPECT_EQ(ra.size(), 9u);  // a new thread gets a new recorder
  EXPECT_NEAR(a.majorant(2), 3.2f, 1e-5f);
  EXPECT_NEAR(b.majorant(6), 2.2f, 1e-5f);
  EXPECT_FLOAT_EQ(b.majorant(2), 0.01f);
}

TEST(PbrtThreadRecorders, DestroyedPoolIsNeverConfusedWithANewOne) {
  pnt::Grid grid;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(2, 0.01f), &grid), PNT_OK);
  std::set<pnt_recorder *> seen;
  for (int i = 0; i < 3; ++i) {
    pnt::ThreadRecorders pool(grid.get());
    std::thread worker([&] {
      pnt_clamp(pool.Local(), 0, 1.f);
    });
    worker.join();
    pnt_pass_stats stats;
    ASSERT_EQ(pool.EndPass(grid.get(), &stats), PNT_OK);
    EXPECT_EQ(stats.evaluations, 1u);  // only this pool's recorder
  }
}

namespace {

struct ProbeProps {  // like pbrt's MediumProperties
  Spectrum4 sigma_a, sigma_s;
};

// Discovery probes only (no tentative points): rays along +x through a
// medium of density 3 * y, split over `threads` workers for `passes` passes.
std::vector<float> ProbeRender(int threads, int passes, int rays,
                               std::vector<uint64_t> *probes) {
  pnt::Registry registry;
  Params params;
  params.bools["progressive"] = true;
  params.ints["majorantres"] = {8};
  params.floats["majorantproberate"] = 0.5f;
  pnt::pbrt::MediumMajorants mm;
  EXPECT_EQ(mm.Attach(params, "probe", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry), "");
  using It = pnt::pbrt::ProgressiveIterator<StockHomogeneousIterator, 4>;
  const Spectrum4 sigma_t = Spec(1.f, 1.f, 1.f, 1.f);
  Pool pool(threads);
  for (int p = 0; p < passes; ++p) {
    pool.Run([&](int worker) {
      for (int k = worker; k < rays; k += threads) {
        const float y = (float(k % 97) + 0.5f) / 97.f;
        const float z = (float(k / 97) + 0.5f) / float(rays / 97 + 1);
        It it(StockHomogeneousIterator(0.f, 1.f, sigma_t), mm, XYZ{0, y, z},
              XYZ{1, 0, 0}, 0.f, 1.f, sigma_t);
        while (auto s = it.Next())
          pnt::pbrt::Probe(it, *s, [&](float) {
            ProbeProps m;
            for (int i = 0; i < 4; ++i) m.sigma_a[i] = m.sigma_s[i] = 1.5f * y;
            return m;
          });
      }
    });
    EXPECT_EQ(registry.EndPassAll(), PNT_OK);
  }
  for (const auto &r : mm.get()->history()) probes->push_back(r.probes);
  const pnt::Grid &g = mm.get()->grid();
  return std::vector<float>(g.majorants(), g.majorants() + g.cell_count());
}

}  // namespace

TEST(PbrtProbesThreaded, ThreadCountIndependent) {
  std::vector<uint64_t> p1, p4;
  std::vector<float> one = ProbeRender(1, 3, 3000, &p1);
  std::vector<float> four = ProbeRender(4, 3, 3000, &p4);
  EXPECT_EQ(p1, p4);
  EXPECT_EQ(one, four);
  EXPECT_GT(p1[0], 0u);
  EXPECT_GT(*std::max_element(one.begin(), one.end()), 2.f);  // raised by probes alone
}
