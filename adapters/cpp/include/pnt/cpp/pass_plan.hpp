// SPDX-License-Identifier: Apache-2.0
// pass_plan.hpp — what the next pass of a progressive render is for:
// a discovery round, a warm-up pass or an image pass, decided by the core's
// pnt_schedule (pnt_schedule.h) from the passes before it.
//
// The renderer-independent step order every adapter follows (pnt-render,
// the pbrt-v4 adapter, the Mitsuba helper through python/pnt/driver.py):
//
//   plan.Start(settings)             once, before the first pass
//   loop:
//     kind = plan.Begin()            DISCOVERY while the schedule discovers,
//                                    WARMUP while its weight is 0, else IMAGE
//     weight = plan.Weight(samples)  0 for DISCOVERY/WARMUP: the film drops it
//                                    (fixed before the pass: never its outcome)
//     ... render the pass (DISCOVERY: probes at plan.DiscoveryPoints()) ...
//     plan.End(stats, samples)       feeds the schedule: end_round after a
//                                    discovery round, end_pass otherwise
//     (or plan.Cancel()              a cancelled pass: as if never begun)
//
// Off (settings.on false): every pass is an IMAGE pass of weight `samples`
// and the schedule is never fed (the paper's method).
//
// Threading: one thread (the one that ends passes) calls everything; the
// kind and weight of the current pass may be read by workers during the
// pass (they change only in Begin and End). Errors: Start returns the
// core's status with its message (pnt_last_error_message); nothing throws.
#ifndef PNT_CPP_PASS_PLAN_HPP
#define PNT_CPP_PASS_PLAN_HPP

#include "handles.hpp"

#include <pnt/pnt.h>

#include <cstdint>
#include <string>

namespace pnt {

// What a pass is for; also shown per pass in the adapters' statistics.
enum class PassKind : char { kNone = '-', kDiscovery = 'D', kWarmup = 'W', kImage = 'I' };

struct PassPlanSettings {
  bool on = true;                 // false: no discovery, no warm-up
  pnt_schedule_desc schedule;     // discovery rounds, budget, warm-up rule
  uint64_t image_passes = 0;      // passes meant to enter the image (0: open)
  uint32_t fixed_points = 0;      // > 0: probe points per segment in every
                                  // round; 0: the schedule's 2^r
  PassPlanSettings() { pnt_schedule_desc_init(&schedule); }
};

class PassPlan {
 public:
  // Creates the schedule. On failure the plan stays started but off (every
  // pass an image pass: what a renderer without pnt's learning phase does)
  // and the core's status is returned with its message.
  pnt_status Start(const PassPlanSettings &settings) {
    started_ = true;
    on_ = settings.on;
    fixed_points_ = settings.fixed_points;
    kind_ = PassKind::kNone;
    Schedule schedule;
    const pnt_status status = Schedule::Create(settings.schedule, settings.image_passes, &schedule);
    schedule_ = std::move(schedule);
    if (status != PNT_OK) on_ = false;
    return status;
  }
  bool started() const { return started_; }
  bool on() const { return on_; }

  // Decides the next pass (see the top of this file).
  PassKind Begin() {
    kind_ = PassKind::kImage;
    if (on_ && pnt_schedule_discovering(schedule_.get()))
      kind_ = PassKind::kDiscovery;
    else if (on_ && pnt_schedule_pass_weight(schedule_.get(), 1.0) == 0.0)
      kind_ = PassKind::kWarmup;
    if (kind_ != PassKind::kImage) ++learning_passes_;
    return kind_;
  }
  PassKind kind() const { return kind_; }
  // The current pass's weight in the image: 0 for a discovery round or a
  // warm-up pass, else `samples` (also outside Begin/End: a renderer that
  // never begins passes keeps every pass).
  double Weight(double samples) const {
    return kind_ == PassKind::kDiscovery || kind_ == PassKind::kWarmup ? 0.0 : samples;
  }
  // Probe points per initial-majorant segment in the current pass (0: none).
  uint32_t DiscoveryPoints() const {
    if (kind_ != PassKind::kDiscovery) return 0u;
    return fixed_points_ > 0 ? fixed_points_ : pnt_schedule_discovery_points(schedule_.get());
  }

  // Ends the current pass with its statistics (all media summed: see
  // AddPassStats) and its samples per pixel.
  void End(const pnt_pass_stats &total, double samples) {
    if (on_) {
      if (kind_ == PassKind::kDiscovery)
        pnt_schedule_end_round(schedule_.get(), &total);
      else
        pnt_schedule_end_pass(schedule_.get(), &total, samples);
    }
    kind_ = PassKind::kNone;
  }

  // Undoes Begin for a pass that was cancelled (never ended): the next
  // Begin decides the same kind again.
  void Cancel() {
    if (kind_ == PassKind::kDiscovery || kind_ == PassKind::kWarmup) --learning_passes_;
    kind_ = PassKind::kNone;
  }

  // Discovery rounds and warm-up passes begun so far.
  uint64_t learning_passes() const { return learning_passes_; }
  // The schedule (null before Start): its accessors, pnt_schedule_done,
  // pnt_schedule_set_image_passes, and pnt::Schedule::Save for checkpoints.
  const Schedule &schedule() const { return schedule_; }
  Schedule &schedule() { return schedule_; }

  // Checkpoints, at a pass boundary: the schedule's versioned bytes
  // (pnt_schedule_save) plus the learning-pass count.
  std::string SaveSchedule() const { return schedule_.Save(); }
  // Restores a saved schedule; its descriptor must be this plan's (the run's
  // settings fix it): CORRUPT_DATA/UNSUPPORTED_VERSION from the core,
  // MISMATCH for another descriptor; nothing changes on error.
  pnt_status RestoreSchedule(const std::string &state, uint64_t learning_passes) {
    Schedule loaded;
    pnt_status status = Schedule::Load(state, &loaded);
    if (status != PNT_OK) return status;
    const pnt_schedule_desc a = loaded.desc(), b = schedule_.desc();
    if (a.discovery_rounds != b.discovery_rounds || a.discovery_budget != b.discovery_budget ||
        a.warmup != b.warmup || a.warmup_max_share != b.warmup_max_share ||
        a.settle_clamp_rate != b.settle_clamp_rate ||
        a.settle_fraction_change != b.settle_fraction_change)
      return pnt_set_error(PNT_ERROR_MISMATCH, "schedule: the saved schedule's settings differ from this run's");
    schedule_ = std::move(loaded);
    learning_passes_ = learning_passes;
    kind_ = PassKind::kNone;
    return PNT_OK;
  }

 private:
  Schedule schedule_;
  bool started_ = false, on_ = false;
  uint32_t fixed_points_ = 0;
  uint64_t learning_passes_ = 0;
  PassKind kind_ = PassKind::kNone;
};

// Sums one medium's pass statistics into the record the schedule is fed
// (evaluations include the discovery probes, clamps the probes that found
// excess; the bias indicator's lengths summed and its fraction recomputed).
inline void AddPassStats(pnt_pass_stats *sum, const pnt_pass_stats &s, uint64_t probes,
                         uint64_t probe_excess) {
  sum->evaluations += s.evaluations + probes;
  sum->clamps += s.clamps + probe_excess;
  sum->invalid += s.invalid;
  sum->dropped += s.dropped;
  sum->cells_exceeded += s.cells_exceeded;
  sum->cells_raised += s.cells_raised;
  if (s.max_excess > sum->max_excess) sum->max_excess = s.max_excess;
  sum->path_length += s.path_length;
  sum->initial_path_length += s.initial_path_length;
  sum->initial_path_fraction =
      sum->path_length > 0.0 ? sum->initial_path_length / sum->path_length : 0.0;
}

}  // namespace pnt

#endif  // PNT_CPP_PASS_PLAN_HPP
