// SPDX-License-Identifier: Apache-2.0
// The progressive driver (adapters/cpp/include/pnt/cpp/progressive_driver.hpp)
// against the recording of the pbrt adapter's pre-driver code on a fixed
// workload (driver_workload.hpp, data/driver_golden.inc): the same grids
// and pass history bit for bit, however the recorders are held, merged or
// checkpointed; and its refusals.
#include <pnt/cpp/progressive_driver.hpp>

#include "driver_workload.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace {

const char *const kGolden =
#include "data/driver_golden.inc"
    ;

// pbrt-v4's wave count for the workload's 256 spp (the image waves of the
// recording: 1 1 2 4 8 16 32 64 64 64).
constexpr uint64_t kImagePasses = 10;

// The workload's two media as pnt::MediumSettings.
std::unique_ptr<pnt::ProgressiveMedium> MakeMedium(const driver_workload::MediumSpec &spec) {
  pnt::MediumSettings s;
  for (int a = 0; a < 3; ++a) s.resolution[a] = spec.resolution[a];
  s.probe_rate = spec.probe_rate;
  s.probe_decay = spec.probe_decay;
  const float lo[3] = {0, 0, 0}, hi[3] = {1, 2, 3};
  std::unique_ptr<pnt::ProgressiveMedium> m;
  EXPECT_EQ(pnt::ProgressiveMedium::Create(spec.name, lo, hi, s, &m), PNT_OK);
  return m;
}

void AddMedia(pnt::ProgressiveDriver *driver) {
  for (const auto &spec : driver_workload::Media()) ASSERT_NE(driver->Add(MakeMedium(spec)), nullptr);
}

// The workload's Api on a driver (the pbrt wave loop: a learning wave's
// samples use the indices spp + k, here only the offset is dumped).
struct DriverApi {
  std::unique_ptr<pnt::ProgressiveDriver> driver{new pnt::ProgressiveDriver};
  int BeginWave(int spp) {
    if (!driver->started()) {
      EXPECT_EQ(driver->Start(kImagePasses), PNT_OK);
    }
    if (driver->BeginPass() == pnt::PassKind::kImage) return 0;
    return spp + int(driver->plan().learning_passes() - 1);
  }
  bool FilmTakesSamples() const { return driver->ImageTakesSamples(); }
  pnt_status EndPassAll(int samples) { return driver->EndPass(double(samples)); }
  size_t size() const { return driver->size(); }
  pnt::ProgressiveMedium *at(size_t i) const { return driver->at(i); }
};

TEST(ProgressiveDriver, ReproducesThePbrtAdaptersRecordedGridsAndHistory) {
  DriverApi api;
  AddMedia(api.driver.get());
  EXPECT_EQ(driver_workload::RunWorkload(api), kGolden);
}

// The pass history holds each pass's weight: 0 for learning passes, the
// wave's samples for image passes (the recording predates the field).
TEST(ProgressiveDriver, HistoryWeightsAreZeroForLearningPassesAndSamplesForImagePasses) {
  DriverApi api;
  AddMedia(api.driver.get());
  driver_workload::RunWorkload(api);
  const std::vector<double> expect = {0, 0, 0, 0, 0, 1, 1, 2, 4, 8, 16, 32, 64, 64, 64};
  for (size_t i = 0; i < api.size(); ++i) {
    const auto &h = api.at(i)->history();
    ASSERT_EQ(h.size(), expect.size());
    for (size_t p = 0; p < h.size(); ++p) EXPECT_EQ(h[p].weight, expect[p]) << "pass " << p;
  }
  EXPECT_EQ(pnt_schedule_entered_samples(api.driver->plan().schedule().get()), 256.0);
}

// Fixed per-worker recorders (pnt-render's pool) instead of per-thread ones.
struct WorkerMedium {
  pnt::ProgressiveMedium *m;
  pnt_recorder *LocalRecorder() { return m->WorkerRecorder(0); }
  float probe_probability() const { return m->probe_probability(); }
  uint32_t discovery_points() const { return m->discovery_points(); }
  float initial_majorant() const { return m->initial_majorant(); }
  const pnt::Grid &grid() const { return m->grid(); }
  void CountProbe(bool e) { m->CountProbe(e); }
  const std::vector<pnt::PassRecord> &history() const { return m->history(); }
};
struct WorkerApi : DriverApi {
  std::vector<WorkerMedium> media;
  WorkerMedium *at(size_t i) { return &media[i]; }
};

TEST(ProgressiveDriver, WorkerRecordersGiveTheSameGridsAndHistory) {
  WorkerApi api;
  AddMedia(api.driver.get());
  for (size_t i = 0; i < api.size(); ++i) {
    ASSERT_EQ(api.driver->at(i)->ReserveWorkers(2), PNT_OK);  // worker 1 stays idle
    api.media.push_back(WorkerMedium{api.driver->at(i)});
  }
  EXPECT_EQ(driver_workload::RunWorkload(api), kGolden);
}

// A merge hook (pnt-render's MPI exchange) sees every pass of every medium.
TEST(ProgressiveDriver, MergeHookReplacesTheMergeWithTheSameOutcome) {
  DriverApi api;
  AddMedia(api.driver.get());
  int merges = 0;
  for (size_t i = 0; i < api.size(); ++i)
    api.driver->at(i)->SetMerge([&merges](pnt_grid *g, pnt_recorder *const *r, size_t n,
                                          pnt_pass_stats *st) {
      ++merges;
      return pnt_grid_end_pass(g, r, n, st);
    });
  EXPECT_EQ(driver_workload::RunWorkload(api), kGolden);
  EXPECT_EQ(merges, 2 * 15);
}

// Saving every state after a wave and resuming on a fresh driver leaves
// no trace: the render goes on exactly as the uninterrupted one.
struct CheckpointApi : DriverApi {
  void AfterWave(int) {
    std::string schedule = driver->plan().SaveSchedule();
    const uint64_t learning = driver->plan().learning_passes();
    std::vector<std::string> grids(size()), states(size());
    for (size_t i = 0; i < size(); ++i) ASSERT_EQ(at(i)->SaveGrid(&grids[i], &states[i]), PNT_OK);
    std::unique_ptr<pnt::ProgressiveDriver> fresh(new pnt::ProgressiveDriver);
    AddMedia(fresh.get());
    ASSERT_EQ(fresh->Start(kImagePasses), PNT_OK);
    ASSERT_EQ(fresh->plan().RestoreSchedule(schedule, learning), PNT_OK) << pnt_last_error_message();
    for (size_t i = 0; i < size(); ++i)
      ASSERT_EQ(fresh->at(i)->RestoreGrid(grids[i], states[i], at(i)->history()), PNT_OK)
          << pnt_last_error_message();
    driver.swap(fresh);
  }
};

TEST(ProgressiveDriver, CheckpointAfterEveryPassResumesBitExactly) {
  CheckpointApi api;
  AddMedia(api.driver.get());
  EXPECT_EQ(driver_workload::RunWorkload(api), kGolden);
}

// The same on a learning grid (observations in the learning state): the
// resumed render equals the uninterrupted one.
TEST(ProgressiveDriver, CheckpointKeepsALearningGridsState) {
  auto run = [](bool checkpoint) {
    std::unique_ptr<pnt::ProgressiveDriver> d(new pnt::ProgressiveDriver);
    pnt::MediumSettings s;
    s.resolution[0] = s.resolution[1] = s.resolution[2] = 4;
    s.learning_rule.flags = PNT_LEARN_DEFAULT;
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    auto make = [&] {
      std::unique_ptr<pnt::ProgressiveMedium> m;
      EXPECT_EQ(pnt::ProgressiveMedium::Create("learning", lo, hi, s, &m), PNT_OK);
      return m;
    };
    d->Add(make());
    EXPECT_EQ(d->Start(6), PNT_OK);
    for (int pass = 0; pass < 12; ++pass) {
      d->BeginPass();
      driver_workload::Trace(*d->at(0), 2, uint64_t(pass));
      EXPECT_EQ(d->EndPass(2), PNT_OK);
      if (!checkpoint) continue;
      std::string grid, state;
      EXPECT_EQ(d->at(0)->SaveGrid(&grid, &state), PNT_OK);
      EXPECT_FALSE(state.empty());
      std::unique_ptr<pnt::ProgressiveDriver> f(new pnt::ProgressiveDriver);
      f->Add(make());
      EXPECT_EQ(f->Start(6), PNT_OK);
      EXPECT_EQ(f->plan().RestoreSchedule(d->plan().SaveSchedule(), d->plan().learning_passes()), PNT_OK);
      EXPECT_EQ(f->at(0)->RestoreGrid(grid, state, d->at(0)->history()), PNT_OK);
      d.swap(f);
    }
    std::string grid, state;
    EXPECT_EQ(d->at(0)->SaveGrid(&grid, &state), PNT_OK);
    return grid + state + d->plan().SaveSchedule();
  };
  EXPECT_EQ(run(true), run(false));
}

TEST(ProgressiveDriver, RestoreGridOfAnotherDescriptorIsRefusedAndChangesNothing) {
  pnt::ProgressiveDriver d;
  AddMedia(&d);
  std::string g0, l0, g1, l1;
  ASSERT_EQ(d.at(0)->SaveGrid(&g0, &l0), PNT_OK);
  ASSERT_EQ(d.at(1)->SaveGrid(&g1, &l1), PNT_OK);
  const pnt_grid *before = d.at(0)->grid().get();
  EXPECT_EQ(d.at(0)->RestoreGrid(g1, l1, {}), PNT_ERROR_MISMATCH);
  EXPECT_NE(std::string(pnt_last_error_message()).find("not this run's"), std::string::npos);
  EXPECT_EQ(d.at(0)->RestoreGrid(g0.substr(0, g0.size() / 2), l0, {}), PNT_ERROR_CORRUPT_DATA);
  EXPECT_EQ(d.at(0)->grid().get(), before);
  // a learning state where this run's grid has none
  EXPECT_EQ(d.at(0)->RestoreGrid(g0, "xyz", {}), PNT_ERROR_MISMATCH);
  // a failing prepare hook (a prior that cannot be set) stops the restore
  EXPECT_EQ(d.at(0)->RestoreGrid(g0, l0, {}, [](pnt_grid *) {
    return pnt_set_error(PNT_ERROR_INVALID_ARGUMENT, "no prior");
  }), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(d.at(0)->grid().get(), before);
  EXPECT_EQ(d.at(0)->RestoreGrid(g0, l0, {}), PNT_OK);
}

TEST(ProgressiveDriver, RestoreScheduleOfOtherSettingsIsRefused) {
  pnt::PassPlan plan;
  pnt::PassPlanSettings s;
  s.schedule.discovery_budget = 100;
  ASSERT_EQ(plan.Start(s), PNT_OK);
  pnt::PassPlan other;
  s.schedule.discovery_budget = 200;
  ASSERT_EQ(other.Start(s), PNT_OK);
  EXPECT_EQ(plan.RestoreSchedule(other.SaveSchedule(), 0), PNT_ERROR_MISMATCH);
  EXPECT_EQ(plan.RestoreSchedule(other.SaveSchedule().substr(0, 20), 0), PNT_ERROR_CORRUPT_DATA);
  EXPECT_EQ(plan.schedule().desc().discovery_budget, 100.0);
}

TEST(ProgressiveDriver, BadSettingsFailWithTheCoresStatusAndMessage) {
  pnt::MediumSettings s;
  s.resolution[1] = 0;
  const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  std::unique_ptr<pnt::ProgressiveMedium> m;
  EXPECT_EQ(pnt::ProgressiveMedium::Create("bad", lo, hi, s, &m), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(m, nullptr);
  EXPECT_STRNE(pnt_last_error_message(), "");
  EXPECT_EQ(pnt::ProgressiveMedium::Adopt("none", pnt::Grid(), s, &m), PNT_ERROR_INVALID_ARGUMENT);
  s.resolution[1] = 4;
  s.learning_rule.flags = PNT_LEARN_TIGHTEN;  // without OBSERVE
  EXPECT_EQ(pnt::ProgressiveMedium::Create("bad", lo, hi, s, &m), PNT_ERROR_INVALID_ARGUMENT);
  s.learning_rule.flags = PNT_LEARN_PAPER;
  s.load_path = "/nonexistent/grid.pntg";
  EXPECT_NE(pnt::ProgressiveMedium::Create("bad", lo, hi, s, &m), PNT_OK);
  EXPECT_EQ(m, nullptr);
  // a schedule the core refuses: the plan stays off (every pass an image pass)
  pnt::PassPlan plan;
  pnt::PassPlanSettings ps;
  ps.schedule.warmup_max_share = 2.0;
  EXPECT_EQ(plan.Start(ps), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_FALSE(plan.on());
  EXPECT_EQ(plan.Begin(), pnt::PassKind::kImage);
  EXPECT_EQ(plan.Weight(4), 4.0);
}

// A failing merge records nothing; the pass ends on the next try.
TEST(ProgressiveDriver, FailedMergeRecordsNothingAndCanBeRetried) {
  pnt::ProgressiveDriver d;
  AddMedia(&d);
  ASSERT_EQ(d.Start(kImagePasses), PNT_OK);
  bool fail = true;
  d.at(0)->SetMerge([&fail](pnt_grid *g, pnt_recorder *const *r, size_t n, pnt_pass_stats *st) {
    if (fail) return pnt_set_error(PNT_ERROR_IO, "exchange failed");
    return pnt_grid_end_pass(g, r, n, st);
  });
  EXPECT_EQ(d.BeginPass(), pnt::PassKind::kDiscovery);
  driver_workload::Trace(*d.at(0), 1, 0);
  EXPECT_EQ(d.EndPass(1), PNT_ERROR_IO);
  EXPECT_TRUE(d.at(0)->history().empty());
  EXPECT_EQ(d.at(1)->history().size(), 1u);  // the other medium still ended
  fail = false;
  EXPECT_EQ(d.at(0)->EndPass(), PNT_OK);
  EXPECT_EQ(d.at(0)->history().size(), 1u);
  EXPECT_GT(d.at(0)->history()[0].stats.evaluations, 0u);
}

// A cancelled pass (ResetPass) leaves the grid and plan as they were.
TEST(ProgressiveDriver, ResetPassDropsTheRecordsOfACancelledPass) {
  pnt::ProgressiveDriver d;
  AddMedia(&d);
  ASSERT_EQ(d.Start(kImagePasses), PNT_OK);
  EXPECT_EQ(d.BeginPass(), pnt::PassKind::kDiscovery);
  EXPECT_EQ(d.at(0)->discovery_points(), 1u);
  driver_workload::Trace(*d.at(0), 4, 0);
  d.ResetPass();
  EXPECT_EQ(d.at(0)->probes(), 0u);
  EXPECT_EQ(d.at(0)->discovery_points(), 0u);
  EXPECT_EQ(d.plan().learning_passes(), 0u);  // as if never begun
  EXPECT_EQ(d.kind(), pnt::PassKind::kNone);
  EXPECT_EQ(d.BeginPass(), pnt::PassKind::kDiscovery);
  EXPECT_EQ(d.plan().learning_passes(), 1u);
  EXPECT_EQ(d.EndPass(1), PNT_OK);
  EXPECT_EQ(d.at(0)->history()[0].stats.evaluations, 0u);
  EXPECT_EQ(d.at(0)->history()[0].stats.cells_raised, 0u);
}

}  // namespace

namespace {

// One worker's share of a pass, pnt-render's way: its own recorder, the
// discovery probes inside the recorder (no CountProbe).
struct WorkerShare {
  pnt_recorder *rec;
  const pnt::Grid *g;
  uint32_t points;
  pnt_recorder *LocalRecorder() { return rec; }
  float probe_probability() const { return 0.f; }
  uint32_t discovery_points() const { return points; }
  float initial_majorant() const { return g->desc().initial_majorant; }
  const pnt::Grid &grid() const { return *g; }
  void CountProbe(bool) {}
};

struct LoopOutcome {
  std::vector<double> weights;
  std::vector<std::string> stats;  // every pass's fields, %a
  std::string grid, learning, schedule;
};

std::string StatsText(const pnt_pass_stats &s) {
  std::string out;
  driver_workload::Append(&out, "%llu %llu %llu %u %u %a %a %a", (unsigned long long)s.evaluations,
                          (unsigned long long)s.clamps, (unsigned long long)s.invalid,
                          s.cells_exceeded, s.cells_raised, double(s.max_excess), s.path_length,
                          s.initial_path_fraction);
  return out;
}

pnt::MediumSettings RenderLikeSettings() {
  pnt::MediumSettings s;
  s.resolution[0] = s.resolution[1] = s.resolution[2] = 4;
  s.learning_rule.flags = PNT_LEARN_DEFAULT;
  return s;
}

pnt_schedule_desc RenderLikeSchedule(uint32_t cells) {
  pnt_schedule_desc sd;
  pnt_schedule_desc_init(&sd);
  sd.discovery_budget = 16.0 * cells;
  return sd;
}

constexpr int kWorkers = 2, kSpp = 2;
constexpr uint64_t kPasses = 8;

// pnt-render's loop today (render.cpp: discover + render_pass), raw core calls.
LoopOutcome RawRenderLoop() {
  LoopOutcome out;
  const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const pnt::MediumSettings ms = RenderLikeSettings();
  pnt_grid_desc gd;
  pnt_grid_desc_init_box(&gd, lo, hi, 4);
  gd.max_majorant = ms.max_majorant;  // pnt-render's --max-majorant (1e6 too)
  pnt::Grid grid;
  EXPECT_EQ(pnt::Grid::Create(gd, &grid), PNT_OK);
  EXPECT_EQ(pnt_grid_set_learning(grid.get(), &ms.learning_rule), PNT_OK);
  pnt::Recorder recs[kWorkers];
  pnt_recorder *raw[kWorkers];
  for (int w = 0; w < kWorkers; ++w) {
    EXPECT_EQ(pnt::Recorder::Create(grid.get(), &recs[w]), PNT_OK);
    raw[w] = recs[w].get();
  }
  pnt::Schedule sched;
  EXPECT_EQ(pnt::Schedule::Create(RenderLikeSchedule(grid.cell_count()), kPasses, &sched), PNT_OK);
  uint64_t seed = 0;
  while (pnt_schedule_discovering(sched.get())) {
    const uint32_t points = pnt_schedule_discovery_points(sched.get());
    for (int w = 0; w < kWorkers; ++w) {
      WorkerShare share{raw[w], &grid, points};
      driver_workload::Trace(share, 1, seed++);
    }
    pnt_pass_stats st;
    EXPECT_EQ(pnt_grid_end_pass(grid.get(), raw, kWorkers, &st), PNT_OK);
    pnt_schedule_end_round(sched.get(), &st);
    out.stats.push_back(StatsText(st));
  }
  while (!pnt_schedule_done(sched.get())) {
    out.weights.push_back(pnt_schedule_pass_weight(sched.get(), kSpp));
    for (int w = 0; w < kWorkers; ++w) {
      WorkerShare share{raw[w], &grid, 0};
      driver_workload::Trace(share, kSpp, seed++);
    }
    pnt_pass_stats st;
    EXPECT_EQ(pnt_grid_end_pass(grid.get(), raw, kWorkers, &st), PNT_OK);
    pnt_schedule_end_pass(sched.get(), &st, kSpp);
    out.stats.push_back(StatsText(st));
  }
  // Recorders go before their grid (pnt_recorder.h: the grid outlives its
  // recorders); the grid moves into m, which is destroyed before recs.
  for (pnt::Recorder &r : recs) r = pnt::Recorder();
  std::unique_ptr<pnt::ProgressiveMedium> m;
  EXPECT_EQ(pnt::ProgressiveMedium::Adopt("raw", std::move(grid), ms, &m), PNT_OK);
  EXPECT_EQ(m->SaveGrid(&out.grid, &out.learning), PNT_OK);
  out.schedule = sched.Save();
  return out;
}

// The same render on the driver, as the adoption plan in the h19 report
// has it: worker recorders, Start(PassPlanSettings), BeginPass loop,
// a cancelled pass (ResetPass) and a checkpoint in the middle.
LoopOutcome DriverRenderLoop() {
  LoopOutcome out;
  const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  auto make = [&](pnt::ProgressiveDriver *d) {
    std::unique_ptr<pnt::ProgressiveMedium> m;
    EXPECT_EQ(pnt::ProgressiveMedium::Create("medium", lo, hi, RenderLikeSettings(), &m), PNT_OK);
    pnt::ProgressiveMedium *state = d->Add(std::move(m));
    EXPECT_EQ(state->ReserveWorkers(kWorkers), PNT_OK);
    pnt::PassPlanSettings ps;
    ps.schedule = RenderLikeSchedule(state->grid().cell_count());
    ps.image_passes = kPasses;
    EXPECT_EQ(d->Start(ps), PNT_OK);
    return state;
  };
  std::unique_ptr<pnt::ProgressiveDriver> d(new pnt::ProgressiveDriver);
  pnt::ProgressiveMedium *state = make(d.get());
  uint64_t seed = 0;
  bool cancelled_once = false, checkpointed = false;
  while (!pnt_schedule_done(d->plan().schedule().get())) {
    const pnt::PassKind kind = d->BeginPass();
    const bool discovery = kind == pnt::PassKind::kDiscovery;
    const double weight = d->Weight(kSpp);
    if (!cancelled_once && kind == pnt::PassKind::kImage) {  // a cancelled pass leaves nothing
      WorkerShare share{state->WorkerRecorder(0), &state->grid(), 0};
      driver_workload::Trace(share, kSpp, 999);
      d->ResetPass();
      cancelled_once = true;
      continue;
    }
    if (!discovery) out.weights.push_back(weight);
    for (int w = 0; w < kWorkers; ++w) {
      WorkerShare share{state->WorkerRecorder(size_t(w)), &state->grid(),
                        d->plan().DiscoveryPoints()};
      driver_workload::Trace(share, discovery ? 1 : kSpp, seed++);
    }
    EXPECT_EQ(d->EndPass(discovery ? 1 : kSpp), PNT_OK);
    out.stats.push_back(StatsText(state->history().back().stats));
    if (!checkpointed && out.weights.size() == 3) {  // resume on a fresh driver
      std::string g, l;
      EXPECT_EQ(state->SaveGrid(&g, &l), PNT_OK);
      std::unique_ptr<pnt::ProgressiveDriver> f(new pnt::ProgressiveDriver);
      pnt::ProgressiveMedium *fs = make(f.get());
      EXPECT_EQ(f->plan().RestoreSchedule(d->plan().SaveSchedule(), d->plan().learning_passes()),
                PNT_OK);
      EXPECT_EQ(fs->RestoreGrid(g, l, state->history()), PNT_OK);
      d.swap(f);
      state = fs;
      checkpointed = true;
    }
  }
  EXPECT_TRUE(cancelled_once && checkpointed);
  EXPECT_EQ(state->SaveGrid(&out.grid, &out.learning), PNT_OK);
  out.schedule = d->plan().SaveSchedule();
  return out;
}

// pnt-render's loop moved onto the driver (with a cancelled pass and a
// checkpoint) takes the same decisions and leaves the same grid, learning
// state and schedule as today's raw core calls.
TEST(ProgressiveDriver, RenderStyleLoopEqualsTheRawCoreCalls) {
  const LoopOutcome raw = RawRenderLoop(), drv = DriverRenderLoop();
  EXPECT_GT(raw.stats.size(), raw.weights.size());  // discovery rounds ran
  EXPECT_EQ(drv.weights, raw.weights);
  EXPECT_EQ(drv.stats, raw.stats);
  EXPECT_FALSE(raw.learning.empty());
  EXPECT_EQ(drv.grid, raw.grid);
  EXPECT_EQ(drv.learning, raw.learning);
  EXPECT_EQ(drv.schedule, raw.schedule);
  EXPECT_NE(std::find(raw.weights.begin(), raw.weights.end(), 0.0), raw.weights.end())
      << "the workload should have a warm-up pass";
}

}  // namespace
