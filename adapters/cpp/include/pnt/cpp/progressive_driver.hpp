// SPDX-License-Identifier: Apache-2.0
// progressive_driver.hpp — the progressive pass loop every renderer adapter
// is built on: the render's progressive media (progressive_medium.hpp:
// grid, recorders, probe policy, history) and its PassPlan (pass_plan.hpp:
// discovery rounds, warm-up, pass weights from pnt_schedule).
//
// A render's pass loop, in this order (the Mitsuba helper mirrors it step
// for step in python/pnt/driver.py):
//
//   driver.Add(medium) ...           every progressive medium (any thread)
//   driver.Start(image_passes)       once: the plan from the media's
//                                    settings (or Start(PassPlanSettings))
//   loop until the image is complete:
//     kind = driver.BeginPass()      DISCOVERY / WARMUP / IMAGE; sets every
//                                    medium's discovery_points()
//     weight = driver.Weight(spp)    0: the film drops this pass
//     ... workers render: medium->LocalRecorder() or WorkerRecorder(i),
//         probes at discovery_points() / probe_probability(),
//         CountProbe(); ImageTakesSamples() says whether to film ...
//     driver.EndPass(spp)            merges every medium (history gets
//                                    stats, grid summary, kind, weight),
//                                    feeds the schedule the summed stats
//   (cancelled pass: driver.ResetPass() instead of EndPass)
//
// A fixed grid (no progressive learning: an oracle or constant majorant)
// runs the same loop with a plan that is off (Start(PassPlanSettings) with
// on = false: every pass IMAGE, weight = samples) and skips EndPass, which
// would count a pass on the grid.
//
// Checkpoints, at a pass boundary: plan().SaveSchedule() and
// learning_passes(), each medium's SaveGrid() and history(); restored with
// plan().RestoreSchedule() and each medium's RestoreGrid().
//
// Threading: Add, size, at are thread-safe; ImageTakesSamples and the
// media's worker calls are for workers during a pass; Start, BeginPass,
// EndPass, ResetPass and the checkpoint calls are pass-boundary calls (one
// thread, workers stopped). Errors: pnt_status with the core's message
// (pnt_last_error_message); nothing throws into the caller.
#ifndef PNT_CPP_PROGRESSIVE_DRIVER_HPP
#define PNT_CPP_PROGRESSIVE_DRIVER_HPP

#include "pass_plan.hpp"
#include "progressive_medium.hpp"

#include <pnt/pnt.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <new>
#include <utility>
#include <vector>

namespace pnt {

class ProgressiveDriver {
 public:
  ProgressiveDriver() = default;
  ProgressiveDriver(const ProgressiveDriver &) = delete;
  ProgressiveDriver &operator=(const ProgressiveDriver &) = delete;

  // Takes a medium; returns it, or nullptr (out of memory, message set).
  ProgressiveMedium *Add(std::unique_ptr<ProgressiveMedium> medium) {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      media_.push_back(std::move(medium));
    } catch (const std::bad_alloc &) {
      pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "progressive driver: out of memory");
      return nullptr;
    }
    return media_.back().get();
  }
  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return media_.size();
  }
  ProgressiveMedium *at(size_t i) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return media_[i].get();
  }

  // The plan of a render of `image_passes` passes from the media's
  // settings: on only when every medium has learning_phase (and there is
  // one); the discovery budget is each medium's discovery_budget x its
  // cells, summed; the probe points the media's largest discovery_points.
  // Errors as PassPlan::Start (the plan is then off).
  pnt_status Start(uint64_t image_passes) {
    PassPlanSettings s;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      s.on = !media_.empty();
      double budget = 0.0;
      int points = 0;
      for (auto &m : media_) {
        const MediumSettings &ms = m->medium_settings();
        s.on = s.on && ms.learning_phase;
        points = std::max(points, ms.discovery_points);
        budget += double(ms.discovery_budget) * std::max(1.0, double(m->grid().cell_count()));
      }
      s.schedule.discovery_budget = budget > 1.0 ? budget : 1.0;
      s.fixed_points = uint32_t(points);
    }
    s.image_passes = image_passes;
    return Start(s);
  }
  // The plan with explicit settings (a renderer with its own budget rule).
  pnt_status Start(const PassPlanSettings &settings) {
    std::lock_guard<std::mutex> lock(mutex_);
    return plan_.Start(settings);
  }
  bool started() const { return plan_.started(); }

  // Begins the next pass (Start first, or it starts an open-ended plan
  // from the media).
  PassKind BeginPass() {
    if (!plan_.started()) (void)Start(0);
    std::lock_guard<std::mutex> lock(mutex_);
    const PassKind kind = plan_.Begin();
    for (auto &m : media_) m->SetDiscoveryPoints(plan_.DiscoveryPoints());
    image_takes_samples_ = kind == PassKind::kImage;
    return kind;
  }
  PassKind kind() const { return plan_.kind(); }
  double Weight(double samples) const { return plan_.Weight(samples); }
  // False during a discovery round or warm-up pass: the film drops samples.
  bool ImageTakesSamples() const { return image_takes_samples_; }

  // The pass boundary: ends every medium's pass and, once started, the
  // plan's (`samples` per pixel). Returns the first failure; the other
  // media still end (a failed one keeps its records and can end again).
  pnt_status EndPass(double samples) {
    std::lock_guard<std::mutex> lock(mutex_);
    pnt_status first = PNT_OK;
    pnt_pass_stats total{};
    const double weight = plan_.Weight(samples);
    for (auto &m : media_) {
      PassRecord r;
      pnt_status s = m->EndPass(&r, plan_.kind(), weight);
      if (s != PNT_OK && first == PNT_OK) first = s;
      if (s == PNT_OK) AddPassStats(&total, r.stats, r.probes, r.probe_excess);
      m->SetDiscoveryPoints(0);
    }
    if (plan_.started()) plan_.End(total, samples);
    image_takes_samples_ = true;
    return first;
  }
  // A cancelled pass: every recorder is reset and the pass is as if never
  // begun (PassPlan::Cancel); the next BeginPass decides it again.
  void ResetPass() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto &m : media_) {
      m->ResetRecorders();
      m->SetDiscoveryPoints(0);
    }
    plan_.Cancel();
    image_takes_samples_ = true;
  }

  const PassPlan &plan() const { return plan_; }
  PassPlan &plan() { return plan_; }  // pass boundaries only

 private:
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<ProgressiveMedium>> media_;
  PassPlan plan_;
  bool image_takes_samples_ = true;
};

}  // namespace pnt

#endif  // PNT_CPP_PROGRESSIVE_DRIVER_HPP
