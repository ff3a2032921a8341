// SPDX-License-Identifier: Apache-2.0
// learning.hpp — the learning phase of a pbrt-v4 render: discovery rounds
// and warm-up waves before the image, driven by pnt_schedule through the
// progressive driver's PassPlan (pnt/cpp/pass_plan.hpp); this file holds
// only what is pbrt's: its waves and sample-index offsets.
//
// pbrt-v4's ImageTileIntegrator renders its samples in waves (1, 1, 2, 4,
// ..., 64, 64, ... samples per pixel) and ends a pnt pass after each wave.
// A render has one plan (Registry::Global()'s driver, aggregated over all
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
// Threading: BeginWave and EndPassAll are pass-boundary calls (one thread,
// workers stopped); FilmTakesSamples() and the media's discovery points are
// read by workers during a wave and written only at boundaries.
#ifndef PNT_PBRT_LEARNING_HPP
#define PNT_PBRT_LEARNING_HPP

#include <pnt/cpp/pass_plan.hpp>
#include <pnt/pnt.h>

#include <cstdint>

namespace pnt {

// What a wave is for (the driver's pass kinds); also shown per pass in the
// --stats table.
using WaveKind = PassKind;

// The number of waves pbrt-v4's ImageTileIntegrator renders for spp samples
// per pixel (first wave 1 spp, then doubling sizes up to 64): the driver's
// image passes.
inline uint64_t PbrtWaveCount(int spp) {
  uint64_t waves = 0;
  for (int start = 0, end = spp < 1 ? spp : 1, next = 1; start < spp; ++waves) {
    start = end;
    end = end + next < spp ? end + next : spp;
    next = 2 * next < 64 ? 2 * next : 64;
  }
  return waves;
}

}  // namespace pnt

#endif  // PNT_PBRT_LEARNING_HPP
