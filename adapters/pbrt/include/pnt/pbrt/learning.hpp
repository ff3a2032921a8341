// SPDX-License-Identifier: Apache-2.0
// learning.hpp — the learning phase of a pbrt-v4 render: discovery rounds
// and warm-up waves before the image, driven by pnt_schedule.
//
// pbrt-v4's ImageTileIntegrator renders its samples in waves (1, 1, 2, 4,
// ..., 64, 64, ... samples per pixel) and ends a pnt pass after each wave.
// A render has one LearningPhase (in Registry::Global(), aggregated over all
// of its progressive media). At the start of every wave the integrator asks
// Registry::BeginWave(spp) which kind of wave it is:
//
//   DISCOVERY  while pnt_schedule_discovering(): a 1-spp wave whose film
//              contributions are dropped; every majorant segment that is still
//              at the grid's initial majorant is probed at
//              "majorantdiscoverypoints" (default 1; 0: the schedule's
//              pnt_schedule_discovery_points() = 2^r) stratified points (recorded
//              only, never used in an estimate), on the rays that a hash
//              selects with probability "majorantdiscoveryshare" (default 1:
//              all). Budget: discovery stops before the evaluations of all
//              rounds (tracking + probes) would pass
//              "majorantdiscoverybudget" (default 16) x the cells of each
//              progressive grid, summed (pnt_schedule.h; round 1 always runs).
//   WARM-UP    while pnt_schedule_pass_weight() is 0: a 1-spp wave, rendered
//              normally and dropped; at most floor(0.125 x image waves).
//   IMAGE      a wave of the image: the film takes every sample.
//
// Learning waves use sample indices spp, spp + 1, ... (never the image's
// 0 .. spp - 1), so the image still gets exactly --spp samples with stock's
// sample indices, and its sample values are independent of the learning
// waves' for pbrt's "independent" sampler (other samplers: the learning
// waves reuse points of the same sequences, which only affects which grid
// the image starts from). Every image wave stays exact for its grid:
// the learning phase only raises majorants earlier.
//
// Off switch: "bool majorantlearning" false on any progressive medium turns
// the whole phase off (the paper's method: every wave enters the image).
// Integrators that never call BeginWave (the wavefront one) keep the old
// behaviour.
//
// Threading: BeginWave and EndWave are pass-boundary calls (one thread,
// workers stopped); FilmTakesSamples() and the media's discovery points are
// read by workers during a wave and written only at boundaries.
#ifndef PNT_PBRT_LEARNING_HPP
#define PNT_PBRT_LEARNING_HPP

#include <pnt/pnt.h>
#include <pnt/pnt_schedule.h>

#include <cstdint>

namespace pnt {

// What a wave is for; also shown per pass in the --stats table.
enum class WaveKind : char { kNone = '-', kDiscovery = 'D', kWarmup = 'W',
                             kImage = 'I' };

// The number of waves pbrt-v4's ImageTileIntegrator renders for spp samples
// per pixel (first wave 1 spp, then doubling sizes up to 64).
inline uint64_t PbrtWaveCount(int spp) {
  uint64_t waves = 0;
  for (int start = 0, end = spp < 1 ? spp : 1, next = 1; start < spp; ++waves) {
    start = end;
    end = end + next < spp ? end + next : spp;
    next = 2 * next < 64 ? 2 * next : 64;
  }
  return waves;
}

class LearningPhase {
 public:
  LearningPhase() = default;
  LearningPhase(const LearningPhase &) = delete;  // owns its schedule
  LearningPhase &operator=(const LearningPhase &) = delete;
  ~LearningPhase() { pnt_schedule_destroy(schedule_); }

  // Starts the schedule for an spp-sample render whose discovery rounds may
  // spend `budget` evaluations in all (the media's "majorantdiscoverybudget"
  // x their cells, summed); `points` > 0: that many probe points per segment
  // in every round instead of 2^r; `on` false: every wave is an image wave.
  void Start(bool on, int spp, double budget, uint32_t points = 0) {
    started_ = true;
    fixed_points_ = points;
    on_ = on;
    spp_ = spp;
    pnt_schedule_desc desc;
    pnt_schedule_desc_init(&desc);
    desc.discovery_budget = budget > 1.0 ? budget : 1.0;
    pnt_schedule_destroy(schedule_);
    schedule_ = nullptr;
    if (pnt_schedule_create(&desc, PbrtWaveCount(spp), &schedule_) != PNT_OK)
      on_ = false;  // only out of memory with the defaults; stay stock-like
  }
  bool started() const { return started_; }
  bool on() const { return on_; }

  // Decides the next wave. Returns the sample-index offset the integrator
  // adds: 0 for an image wave, spp + k for the k-th learning wave.
  int Begin() {
    kind_ = WaveKind::kImage;
    if (on_ && pnt_schedule_discovering(schedule_))
      kind_ = WaveKind::kDiscovery;
    else if (on_ && pnt_schedule_pass_weight(schedule_, 1.0) == 0.0)
      kind_ = WaveKind::kWarmup;
    if (kind_ == WaveKind::kImage) return 0;
    return spp_ + learning_waves_++;
  }
  WaveKind kind() const { return kind_; }
  // Probe points per initial-majorant segment in the current wave (0: none).
  uint32_t DiscoveryPoints() const {
    if (kind_ != WaveKind::kDiscovery) return 0u;
    return fixed_points_ > 0 ? fixed_points_
                             : pnt_schedule_discovery_points(schedule_);
  }

  // Ends the current wave with the statistics of all media summed
  // (evaluations include the discovery probes, clamps the probes that found
  // excess). samples: samples per pixel of the wave.
  void End(const pnt_pass_stats &total, int samples) {
    if (!on_) return;
    if (kind_ == WaveKind::kDiscovery)
      pnt_schedule_end_round(schedule_, &total);
    else
      pnt_schedule_end_pass(schedule_, &total, double(samples));
    kind_ = WaveKind::kNone;
  }

  const pnt_schedule *schedule() const { return schedule_; }  // NULL before Start
  int learning_waves() const { return learning_waves_; }

 private:
  pnt_schedule *schedule_ = nullptr;
  bool started_ = false, on_ = false;
  int spp_ = 0;
  uint32_t fixed_points_ = 0;
  int learning_waves_ = 0;
  WaveKind kind_ = WaveKind::kNone;
};

// Sums per-medium pass statistics into one record for the schedule (the
// bias indicator: summed lengths, fraction recomputed).
inline void AddPassStats(pnt_pass_stats *sum, const pnt_pass_stats &s,
                         uint64_t probes, uint64_t probe_excess) {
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

#endif  // PNT_PBRT_LEARNING_HPP
