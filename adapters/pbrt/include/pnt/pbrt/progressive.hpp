// SPDX-License-Identifier: Apache-2.0
// progressive.hpp — pbrt-v4's names for the progressive driver
// (pnt/cpp/progressive_driver.hpp, which does the work): the parameters, a
// medium with its pbrt settings, and the render's registry of media.
//
//   Settings              the per-medium parameters (progressive,
//                         initialmajorant, majorantres, deltas, files,
//                         majorantlearning, ...) -> pnt::MediumSettings
//   ProgressiveMajorants  pnt::ProgressiveMedium + its pbrt Settings
//   Registry              a pnt::ProgressiveDriver over every medium of a
//                         render; BeginWave/EndPassAll are pbrt's wave loop,
//                         Report/SaveAll its --stats and "majorantfile"
//   (learning.hpp)        how pbrt's waves map to the driver's passes
#ifndef PNT_PBRT_PROGRESSIVE_HPP
#define PNT_PBRT_PROGRESSIVE_HPP

#include <pnt/cpp/handles.hpp>
#include <pnt/cpp/progressive_driver.hpp>

#include <pnt/pnt.h>

#include "learning.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace pnt {

// Per-medium settings. Defaults are the core's (PNT_DEFAULT_*: the paper
// code's 0.01 and delta 0.2).
struct Settings {
  bool progressive = false;       // "bool progressive"
  float initial_majorant = PNT_DEFAULT_INITIAL_MAJORANT; // "float initialmajorant"
  uint32_t resolution[3] = {16, 16, 16}; // "integer majorantres" (1 or 3)
  float delta_absolute = PNT_DEFAULT_DELTA_ABSOLUTE;     // "float majorantdelta"
  float delta_relative = PNT_DEFAULT_DELTA_RELATIVE;     // "float majorantdeltarelative"
  // "float majorantmax": the outlier guard rail. One absurd density (a shader
  // bug returning 1e30) would otherwise become its cell's majorant for good
  // and make every later ray through it take ~majorant x length steps. 1e6
  // density units is far above any physical medium (pnt-render's default
  // --max-majorant too); a cell that reaches it is reported by --stats.
  float max_majorant = kDefaultMaxMajorant;
  std::string save_path;          // "string majorantfile": save at the end
                                  // (relative: beside the image)
  std::string load_path;          // "string loadmajorants": warm start
  float probe_rate = 0.f;         // "float majorantproberate": discovery
                                  // probes (0: off), see medium.hpp
  float probe_decay = 1.f;        // "float majorantprobedecay"
  bool learning = true;           // "bool majorantlearning": discovery and
                                  // warm-up before the image (learning.hpp)
  float discovery_share = 1.f;    // "float majorantdiscoveryshare": share of
                                  // the rays of a discovery wave that probe
                                  // (hashed per ray; (0, 1])
  float discovery_budget = 16.f;  // "float majorantdiscoverybudget": most
                                  // evaluations of all discovery rounds per
                                  // grid cell (> 0)
  int discovery_points = 1;       // "integer majorantdiscoverypoints": probe
                                  // points per segment in every discovery
                                  // round (0: 2^r in round r, doubling;
                                  // 1 measured cheaper at equal bias)
};

// Reads Settings from a pbrt-v4 ParameterDictionary (or anything with its
// GetOneBool/GetOneFloat/GetIntArray/GetOneString). Every parameter is read
// even when progressive is off, so pbrt never warns that one is unused.
// Returns "" or a message for a bad majorantres.
template <typename Params>
std::string ReadSettings(const Params &params, int default_resolution,
                         Settings *out) {
  Settings s;
  s.progressive = params.GetOneBool("progressive", false);
  s.initial_majorant = static_cast<float>(
      params.GetOneFloat("initialmajorant", PNT_DEFAULT_INITIAL_MAJORANT));
  s.delta_absolute = static_cast<float>(
      params.GetOneFloat("majorantdelta", PNT_DEFAULT_DELTA_ABSOLUTE));
  s.delta_relative = static_cast<float>(
      params.GetOneFloat("majorantdeltarelative", PNT_DEFAULT_DELTA_RELATIVE));
  s.max_majorant =
      static_cast<float>(params.GetOneFloat("majorantmax", kDefaultMaxMajorant));
  s.save_path = params.GetOneString("majorantfile", "");
  s.load_path = params.GetOneString("loadmajorants", "");
  s.probe_rate =
      static_cast<float>(params.GetOneFloat("majorantproberate", 0.f));
  s.probe_decay =
      static_cast<float>(params.GetOneFloat("majorantprobedecay", 1.f));
  s.learning = params.GetOneBool("majorantlearning", true);
  s.discovery_share =
      static_cast<float>(params.GetOneFloat("majorantdiscoveryshare", 1.f));
  s.discovery_budget =
      static_cast<float>(params.GetOneFloat("majorantdiscoverybudget", 16.f));
  s.discovery_points = params.GetOneInt("majorantdiscoverypoints", 1);
  if (s.discovery_points < 0 || s.discovery_points > 64)
    return "\"majorantdiscoverypoints\" must be in [0, 64]";
  if (!(s.discovery_share > 0.f && s.discovery_share <= 1.f))
    return "\"majorantdiscoveryshare\" must be in (0, 1]";
  if (!(s.discovery_budget > 0.f) || !std::isfinite(s.discovery_budget))
    return "\"majorantdiscoverybudget\" must be finite and > 0";
  if (!(s.max_majorant >= s.initial_majorant) || !std::isfinite(s.max_majorant))
    return "\"majorantmax\" must be finite and >= \"initialmajorant\"";
  if (!(s.probe_rate >= 0.f) || !std::isfinite(s.probe_rate))
    return "\"majorantproberate\" must be finite and >= 0";
  if (!(s.probe_decay >= 0.f) || !std::isfinite(s.probe_decay))
    return "\"majorantprobedecay\" must be finite and >= 0";
  std::vector<int> res = params.GetIntArray("majorantres");
  if (res.empty()) res = {default_resolution};
  if (res.size() != 1 && res.size() != 3)
    return "\"majorantres\" takes 1 or 3 integers";
  for (int axis = 0; axis < 3; ++axis) {
    int r = res[res.size() == 1 ? 0 : axis];
    if (r < 1 || r > static_cast<int>(PNT_MAX_RESOLUTION))
      return "\"majorantres\" must be in [1, " +
             std::to_string(PNT_MAX_RESOLUTION) + "]";
    s.resolution[axis] = static_cast<uint32_t>(r);
  }
  *out = s;
  return "";
}

// The driver's settings from the pbrt ones (the parameter names above are
// the only thing this adapter adds to pnt::MediumSettings).
inline MediumSettings ToMediumSettings(const Settings &s) {
  MediumSettings m;
  m.initial_majorant = s.initial_majorant;
  for (int a = 0; a < 3; ++a) m.resolution[a] = s.resolution[a];
  m.delta_absolute = s.delta_absolute;
  m.delta_relative = s.delta_relative;
  m.max_majorant = s.max_majorant;
  m.load_path = s.load_path;
  m.probe_rate = s.probe_rate;
  m.probe_decay = s.probe_decay;
  m.learning_phase = s.learning;
  m.discovery_budget = s.discovery_budget;
  m.discovery_points = s.discovery_points;
  return m;
}

// One progressive medium of a pbrt render: pnt::ProgressiveMedium with its
// pbrt Settings (majorantfile, majorantdiscoveryshare and the rest).
class ProgressiveMajorants : public ProgressiveMedium {
 public:
  // Creates the grid over [box_min, box_max] (the medium's own space) at
  // settings.initial_majorant, then warm-starts from load_path if given.
  // Returns nullptr and sets *error on failure.
  static std::unique_ptr<ProgressiveMajorants> Create(
      std::string name, const float box_min[3], const float box_max[3],
      const Settings &settings, std::string *error) {
    Grid grid;
    const MediumSettings ms = ToMediumSettings(settings);
    pnt_status status = MakeGrid(box_min, box_max, ms, &grid);
    ProgressiveMajorants *m = nullptr;
    if (status == PNT_OK) {
      m = new (std::nothrow) ProgressiveMajorants(name, std::move(grid), settings, ms);
      if (m == nullptr)
        status = pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "out of memory");
    }
    if (status != PNT_OK) {
      *error = name + ": " + ErrorString(status);
      return nullptr;
    }
    return std::unique_ptr<ProgressiveMajorants>(m);
  }

  const Settings &settings() const { return settings_; }

 private:
  ProgressiveMajorants(std::string name, Grid grid, const Settings &settings,
                       const MediumSettings &ms)
      : ProgressiveMedium(std::move(name), std::move(grid), ms), settings_(settings) {}
  Settings settings_;
};

// Every progressive medium of a render, on one pnt::ProgressiveDriver.
// Thread-safe registration (pbrt may create media from several threads);
// BeginWave, EndPassAll, Report and SaveAll are pass-boundary calls (one
// thread, workers stopped).
class Registry {
 public:
  // The process-wide registry the pbrt-v4 patch uses.
  static Registry &Global() {
    static Registry registry;
    return registry;
  }

  ProgressiveMajorants *Add(std::unique_ptr<ProgressiveMajorants> media) {
    return static_cast<ProgressiveMajorants *>(driver_.Add(std::move(media)));
  }

  size_t size() const { return driver_.size(); }
  ProgressiveMajorants *at(size_t i) const {
    return static_cast<ProgressiveMajorants *>(driver_.at(i));  // only Add adds
  }

  // The start of a wave of `spp`-sample render (learning.hpp): starts the
  // driver's plan on the first call (pbrt's wave count as the image
  // passes), decides the wave's kind. Returns the sample-index offset (0:
  // an image wave; spp + k: the k-th learning wave, whose film
  // contributions are dropped).
  int BeginWave(int spp) {
    if (!driver_.started()) (void)driver_.Start(PbrtWaveCount(spp));  // fails: stock-like
    if (driver_.BeginPass() == WaveKind::kImage) return 0;
    return spp + int(driver_.plan().learning_passes() - 1);
  }

  // False during a learning wave: the integrator drops the film sample.
  bool FilmTakesSamples() const { return driver_.ImageTakesSamples(); }
  const PassPlan &plan() const { return driver_.plan(); }
  ProgressiveDriver &driver() { return driver_; }

  // The pass boundary: ends the pass of every registered medium and, after
  // BeginWave, the wave (`samples` per pixel) in the learning phase. Returns
  // the first failure (the others still end; a failed one can be retried).
  pnt_status EndPassAll(int samples = 0) { return driver_.EndPass(double(samples)); }

  // Per-medium, per-pass statistics as text. Passes 0..15, then powers of
  // two, then the last one, so a 4096-pass wavefront render stays short.
  std::string Report() const {
    std::string out;
    for (size_t i = 0; i < size(); ++i) out += ReportMedium(i, *at(i));
    return out;
  }

  // The outlier guard rail made visible: cells whose majorant reached
  // "majorantmax" (an outlier density, or a medium denser than the cap).
  static std::string CapWarning(const ProgressiveMajorants &m) {
    const pnt_grid_desc d = m.grid().desc();
    const float *maj = m.grid().majorants();
    uint32_t at_cap = 0;
    for (uint32_t c = 0; c < m.grid().cell_count(); ++c) at_cap += maj[c] >= d.max_majorant;
    if (at_cap == 0) return "";
    char line[256];
    std::snprintf(line, sizeof line,
                  "  WARNING: %u cells reached \"majorantmax\" %g: an outlier density "
                  "(NaN-free but absurd) or a medium denser than the cap; the clamp "
                  "biases those cells until the cap is raised\n",
                  at_cap, double(d.max_majorant));
    return line;
  }

  // One medium's part of Report().
  static std::string ReportMedium(size_t i, const ProgressiveMajorants &m) {
    std::string out;
    char line[512];
    {
      const pnt_grid_desc d = m.grid().desc();
      std::snprintf(line, sizeof line,
                    "pnt progressive majorants: medium %zu \"%s\", grid %ux%ux%u,"
                    " initial %g, delta %g + %g*d\n",
                    i, m.name().c_str(), d.resolution[0], d.resolution[1],
                    d.resolution[2], double(d.initial_majorant),
                    double(d.delta_absolute), double(d.delta_relative));
      out += line;
      out += "  pass   evaluations        clamps  exceeded    raised"
             "  max_excess  mean_majorant  majorant_integral  init_path  wave\n";
      uint64_t evaluations = 0, clamps = 0, invalid = 0, dropped = 0,
               probes = 0, learning_evaluations = 0, learning_waves = 0;
      const auto &h = m.history();
      for (size_t p = 0; p < h.size(); ++p) {
        const pnt_pass_stats &s = h[p].stats;
        evaluations += s.evaluations;
        clamps += s.clamps;
        invalid += s.invalid;
        dropped += s.dropped;
        probes += h[p].probes;
        if (h[p].kind == WaveKind::kDiscovery || h[p].kind == WaveKind::kWarmup) {
          learning_evaluations += s.evaluations + h[p].probes;
          ++learning_waves;
        }
        bool shown = p < 16 || (p & (p + 1)) == 0 || p + 1 == h.size();
        if (!shown) continue;
        std::snprintf(line, sizeof line,
                      "  %4" PRIu64 " %13" PRIu64 " %13" PRIu64
                      " %9u %9u %11.4g %14.6g %18.6g %9.2f%%     %c\n",
                      s.pass_index, s.evaluations, s.clamps, s.cells_exceeded,
                      s.cells_raised, double(s.max_excess),
                      h[p].after.mean_majorant, h[p].after.majorant_integral,
                      100.0 * s.initial_path_fraction, char(h[p].kind));
        out += line;
      }
      std::snprintf(line, sizeof line,
                    "  total: %zu passes, %" PRIu64 " evaluations, %" PRIu64
                    " clamps, %" PRIu64 " invalid, %" PRIu64 " dropped\n",
                    h.size(), evaluations, clamps, invalid, dropped);
      out += line;
      out += CapWarning(m);
      if (m.settings().probe_rate > 0.f || probes > 0) {
        std::snprintf(line, sizeof line,
                      "  probes: rate %g, decay %g: %" PRIu64
                      " density evaluations (not in the table above)\n",
                      double(m.settings().probe_rate),
                      double(m.settings().probe_decay), probes);
        out += line;
      }
      if (learning_waves > 0) {
        std::snprintf(line, sizeof line,
                      "  learning: %" PRIu64 " waves (D discovery, W warm-up;"
                      " dropped from the image), %" PRIu64
                      " density evaluations incl. probes\n",
                      learning_waves, learning_evaluations);
        out += line;
      }
      out += "  init_path: share of the majorant path handed to the integrator"
             " that lay in cells still at the initial majorant (the bias"
             " indicator; it settles at the share of empty space)\n";
      if (h.empty())
        out += "  warning: no pass ever ended: this integrator has no pass"
               " boundary, so the majorants were never raised\n";
    }
    return out;
  }

  // Saves each medium that asked for it ("majorantfile"); a relative path is
  // put beside `image_filename`. Returns "" or the messages of failures.
  std::string SaveAll(const std::string &image_filename) const {
    std::string errors;
    for (size_t i = 0; i < size(); ++i) {
      const ProgressiveMajorants *m = at(i);
      std::string path = m->settings().save_path;
      if (path.empty()) continue;
      path = Beside(image_filename, path);
      pnt_status s = m->grid().Save(path);
      if (s != PNT_OK) errors += path + ": " + ErrorString(s) + "\n";
    }
    return errors;
  }

  // `name` in the directory of `file` unless `name` is absolute.
  static std::string Beside(const std::string &file, const std::string &name) {
    if (!name.empty() && name[0] == '/') return name;
    size_t slash = file.find_last_of('/');
    if (slash == std::string::npos) return name;
    return file.substr(0, slash + 1) + name;
  }

 private:
  ProgressiveDriver driver_;
};

}  // namespace pnt

#endif  // PNT_PBRT_PROGRESSIVE_HPP
