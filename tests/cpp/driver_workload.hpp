// SPDX-License-Identifier: Apache-2.0
// driver_workload.hpp — a fixed synthetic progressive render (two media,
// pbrt-v4-style waves of 1, 1, 2, ..., 64 samples, discovery probes, random
// probes, an outlier and a NaN density) and a text dump of what it left:
// every pass's statistics, kind and probes, and the grids' majorants, all
// floats in %a (exact).
//
// It runs against any driver-like API through `Api` (see RunWorkload), so
// the same workload ran on the pbrt adapter's pre-driver code to record
// data/driver_golden.inc (tools: driver_record_gen.cpp) and runs on
// pnt::ProgressiveDriver in test_driver.cpp: the driver must reproduce the
// recording bit for bit.
#ifndef PNT_TESTS_DRIVER_WORKLOAD_HPP
#define PNT_TESTS_DRIVER_WORKLOAD_HPP

#include <pnt/pnt.h>

#include <algorithm>
#include <cinttypes>
#include <cstdarg>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace driver_workload {

struct Rng {  // splitmix64: the same numbers on every platform
  uint64_t s;
  uint64_t Next() {
    uint64_t x = (s += 0x9e3779b97f4a7c15ull);
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  }
  float Unit() { return float(Next() >> 40) * (1.f / 16777216.f); }
};

// The medium's density: a per-cell level (a quarter of the cells empty)
// times a random factor; one outlier and one NaN per wave and medium.
inline float Density(uint32_t cell, Rng &rng) {
  const uint32_t h = (cell * 2654435761u) >> 7;
  if (h % 4 == 0) return 0.f;
  return (0.25f + 4.f * float(h % 97) / 97.f) * rng.Unit();
}

// One medium's share of a wave of `samples` samples per pixel. `Medium`
// offers LocalRecorder(), probe_probability(), discovery_points(),
// initial_majorant(), grid() (a pnt::Grid) and CountProbe(bool).
template <typename Medium>
void Trace(Medium &m, int samples, uint64_t seed) {
  Rng rng{seed};
  pnt_recorder *rec = m.LocalRecorder();
  const uint32_t cells = m.grid().cell_count();
  const float initial = m.initial_majorant();
  for (int ray = 0; ray < 40 * samples; ++ray) {
    const int segments = 1 + int(rng.Next() % 6);
    double length = 0, initial_length = 0;
    for (int s = 0; s < segments; ++s) {
      const uint32_t cell = uint32_t(rng.Next() % cells);
      const float len = 0.05f + 0.3f * rng.Unit();
      const float maj = m.grid().majorant(cell);
      length += len;
      if (maj == initial) initial_length += len;
      if (maj == initial) {
        for (uint32_t i = 0; i < m.discovery_points(); ++i) {
          const float d = Density(cell, rng);
          pnt_recorder_record(rec, cell, d);
          m.CountProbe(d > maj);
        }
        const float p = m.probe_probability();
        if (p > 0.f && rng.Unit() < p) {
          const float d = Density(cell, rng);
          pnt_recorder_record(rec, cell, d);
          m.CountProbe(d > maj);
        }
      }
      const int points = std::min(8, int(maj * len + rng.Unit()));
      for (int i = 0; i < points; ++i) pnt_clamp(rec, cell, Density(cell, rng));
    }
    pnt_recorder_add_path(rec, length, initial_length);
  }
  pnt_clamp(rec, uint32_t(seed % cells), 1e30f);  // an outlier: capped
  pnt_clamp(rec, uint32_t(seed % cells), std::numeric_limits<float>::quiet_NaN());
}

// The two media of the workload: a 4^3 grid with the defaults and a
// 3x2x5 grid with random probes.
struct MediumSpec {
  const char *name;
  uint32_t resolution[3];
  float probe_rate, probe_decay;
};
inline std::vector<MediumSpec> Media() {
  return {{"cube", {4, 4, 4}, 0.f, 1.f}, {"slab", {3, 2, 5}, 0.5f, 0.5f}};
}

inline void Append(std::string *out, const char *format, ...)
    __attribute__((format(printf, 2, 3)));
inline void Append(std::string *out, const char *format, ...) {
  char line[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof line, format, args);
  va_end(args);
  *out += line;
}

// Api::AfterWave(wave), when Api has it, runs after every ended wave (the
// checkpoint test saves and restores there).
template <typename Api>
auto AfterWave(Api &api, int wave, int) -> decltype(api.AfterWave(wave), void()) {
  api.AfterWave(wave);
}
template <typename Api>
void AfterWave(Api &, int, long) {}

// Runs the wave loop of pbrt-v4's ImageTileIntegrator (spp 256: waves of
// 1, 1, 2, 4, ..., 64, learning waves before them) on `api` and dumps the
// outcome. `Api` offers BeginWave(spp) -> offset, FilmTakesSamples(),
// EndPassAll(samples) -> pnt_status, size(), at(i) -> Medium*, and
// Medium::history() (records with stats, after, probes, probe_excess, kind).
template <typename Api>
std::string RunWorkload(Api &api) {
  const int spp = 256;
  std::string out;
  int waveStart = 0, waveEnd = 1, nextWaveSize = 1, wave = 0;
  while (waveStart < spp) {
    const int offset = api.BeginWave(spp);
    Append(&out, "wave %d offset %d film %d\n", wave, offset, int(api.FilmTakesSamples()));
    for (size_t i = 0; i < api.size(); ++i)
      Trace(*api.at(i), waveEnd - waveStart, uint64_t(wave) * 1000 + i);
    const pnt_status status = api.EndPassAll(waveEnd - waveStart);
    Append(&out, "end %d\n", int(status));
    AfterWave(api, wave, 0);
    ++wave;
    if (offset > 0) continue;
    waveStart = waveEnd;
    waveEnd = std::min(spp, waveEnd + nextWaveSize);
    nextWaveSize = std::min(2 * nextWaveSize, 64);
  }
  for (size_t i = 0; i < api.size(); ++i) {
    auto &m = *api.at(i);
    Append(&out, "medium %zu passes %" PRIu64 "\n", i, m.grid().pass_count());
    for (const auto &r : m.history()) {
      const pnt_pass_stats &s = r.stats;
      Append(&out,
             "  pass %" PRIu64 " kind %c ev %" PRIu64 " cl %" PRIu64 " inv %" PRIu64
             " drop %" PRIu64 " exc %u rai %u mx %a@%u path %a init %a frac %a"
             " probes %" PRIu64 "/%" PRIu64 " mean %a int %a\n",
             s.pass_index, char(r.kind), s.evaluations, s.clamps, s.invalid, s.dropped,
             s.cells_exceeded, s.cells_raised, double(s.max_excess), s.max_excess_cell,
             s.path_length, s.initial_path_length, s.initial_path_fraction, r.probes,
             r.probe_excess, r.after.mean_majorant, r.after.majorant_integral);
    }
    out += "  majorants";
    for (uint32_t c = 0; c < m.grid().cell_count(); ++c)
      Append(&out, " %a", double(m.grid().majorant(c)));
    out += "\n";
  }
  return out;
}

}  // namespace driver_workload

#endif  // PNT_TESTS_DRIVER_WORKLOAD_HPP
