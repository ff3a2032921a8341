// SPDX-License-Identifier: Apache-2.0
// medium.hpp — what a pbrt-v4 medium and SampleT_maj use. No pbrt header is
// included: pbrt's types are template parameters (duck typing), so this
// compiles and is tested without pbrt-v4.
//
// A medium that can be progressive keeps a MediumMajorants member (a handle,
// empty when "progressive" is off) and makes its MajorantIterator a
// ProgressiveIterator<StockIterator, NSpectrumSamples>. That iterator yields
// the stock segments when the medium is not progressive (bit-identical to
// stock pbrt) and pnt-grid segments when it is, remembering the cell of the
// segment being sampled. SampleT_maj then calls ClampAndRecord between
// SamplePoint and the integrator's callback; for any other iterator type
// ClampAndRecord does nothing.
//
// Discovery probes ("float majorantproberate" c > 0): SampleT_maj calls
// Probe(iter, segment, sample_point) once per visited segment. A segment
// whose majorant still equals the grid's initial value is probed with
// probability min(1, c / (1 + n)^decay) (n = passes ended): the medium is
// evaluated once at a uniform point of the segment and the density is only
// recorded (so the cell can be raised at the pass end), never used in the
// estimate. The coin and the point come from a hash of the ray (medium-space
// origin and direction), the segment's index along it and the pass, not from
// pbrt's sampler or RNG: every estimate, free flight and weight of the pass
// is bit-identical with probes on or off, so each pass stays an exact
// estimator of its clamped medium; probes only make later grids larger
// earlier. See docs/trackers.md, "Discovery probes".
//
// Discovery rounds (learning.hpp): in a discovery wave every segment still at
// the initial majorant is probed at k = pnt_schedule_discovery_points()
// stratified points (point i uniform in [i/k, (i+1)/k) of the segment, from
// the same hash), recorded only, like the probes above.
//
// Pass boundary: the integrator calls BeginWave(spp) before each sample wave
// (the returned offset moves a learning wave's sample indices past the
// image's), drops film samples while FilmTakesSamples() is false, and calls
// EndPass(samples) after the wave's ParallelFor returned; PrintStats() and
// SaveLearned() at the end. Integrators that only call EndPass() (pbrt's
// wavefront one) have no learning phase.
#ifndef PNT_PBRT_MEDIUM_HPP
#define PNT_PBRT_MEDIUM_HPP

#include <pnt/cpp/clamp.hpp>
#include "progressive.hpp"
#include "segment_iterator.hpp"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

namespace pnt {
namespace pbrt {

// A medium's handle on its progressive state; empty = stock behaviour. The
// state itself is owned by Registry::Global() (pbrt never frees media).
class MediumMajorants {
 public:
  // Reads the parameters (all of them, always) and, if "progressive" is on,
  // creates the grid over `bounds` (pbrt Bounds3f: pMin/pMax with x, y, z,
  // in the medium's space). Returns "" or an error message for ErrorExit.
  template <typename Params, typename Bounds>
  std::string Attach(const Params &params, const char *medium_name,
                     const Bounds &bounds, int default_resolution,
                     Registry &registry = Registry::Global()) {
    Settings settings;
    std::string error = ReadSettings(params, default_resolution, &settings);
    if (!error.empty() || !settings.progressive) return error;
    const float lo[3] = {float(bounds.pMin.x), float(bounds.pMin.y),
                         float(bounds.pMin.z)};
    const float hi[3] = {float(bounds.pMax.x), float(bounds.pMax.y),
                         float(bounds.pMax.z)};
    auto created = ProgressiveMajorants::Create(medium_name, lo, hi, settings,
                                                &error);
    if (!created) return error;
    state_ = registry.Add(std::move(created));
    return "";
  }

  ProgressiveMajorants *get() const { return state_; }
  explicit operator bool() const { return state_ != nullptr; }

 private:
  ProgressiveMajorants *state_ = nullptr;
};

// The majorant iterator of a medium that can be progressive. StockIterator
// is pbrt's (DDAMajorantIterator, HomogeneousMajorantIterator); its Next()
// type (pstd::optional<RayMajorantSegment>) is what this Next() returns, so
// SampleT_maj is unchanged apart from the ClampAndRecord call.
template <typename StockIterator, int N>
class ProgressiveIterator {
 public:
  using Stock = StockIterator;
  using Optional = decltype(std::declval<StockIterator &>().Next());
  using Segment = typename Optional::value_type;
  using Spectrum = std::decay_t<decltype(std::declval<Segment &>().sigma_maj)>;

  // Yields nothing (a ray that missed the medium's bounds).
  ProgressiveIterator() = default;

  // `stock` is used when `majorants` is empty; otherwise the ray (origin,
  // direction: x/y/z points/vectors in the medium's space) is walked through
  // the pnt grid over [tMin, tMax] with extinction-per-density sigma_t.
  template <typename Point, typename Vector>
  ProgressiveIterator(const StockIterator &stock,
                      const MediumMajorants &majorants, const Point &origin,
                      const Vector &direction, float tMin, float tMax,
                      const Spectrum &sigma_t)
      : stock_(stock) {
    ProgressiveMajorants *state = majorants.get();
    if (state == nullptr) return;
    const float o[3] = {float(origin.x), float(origin.y), float(origin.z)};
    const float d[3] = {float(direction.x), float(direction.y),
                        float(direction.z)};
    progressive_ = true;
    state_ = state;
    recorder_ = state->LocalRecorder();
    length_scale_ = std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] +
                              double(d[2]) * d[2]);
    if (state->probe_probability() > 0.f || state->discovery_points() > 0)
      probe_key_ = ProbeKey(o, d, pnt_grid_pass_count(state->grid().get()));
    discovery_key_ = Mix(probe_key_ ^ 0x5851f42d4c957f2dull);
    pnt_ = SegmentIterator<Spectrum, N>(state->grid().get(), o, d, tMin, tMax,
                                        sigma_t);
  }

  Optional Next() {
    if (!progressive_) return stock_.Next();
    auto s = pnt_.Next();
    if (!s) return Optional();
    cell_ = s->cell;
    majorant_ = s->majorant;
    ++segment_index_;
    // The bias indicator (pnt_pass_stats.initial_path_fraction): every
    // segment handed to the integrator counts whole (pbrt abandons the
    // iterator at a collision, so the path is reported per segment).
    const double len = double(s->tMax - s->tMin) * length_scale_;
    pnt_recorder_add_path(recorder_, len,
                          majorant_ == state_->initial_majorant() ? len : 0.0);
    return Optional(Segment{s->tMin, s->tMax, s->sigma_maj});
  }

  bool progressive() const { return progressive_; }
  pnt_recorder *recorder() const { return recorder_; }
  uint32_t cell() const { return cell_; }        // of the last segment
  float majorant() const { return majorant_; }   // of the last segment
  const StockIterator &stock() const { return stock_; }
  uint32_t segment_index() const { return segment_index_; }  // 1 = first

  // Discovery-round probe points for the last segment: k > 0 if it is still
  // at the initial majorant in a discovery wave; point i's position in
  // [i/k, (i+1)/k) is DiscoveryPoint(i, k). Deterministic like below.
  // Rays outside the hashed share "majorantdiscoveryshare" get none.
  uint32_t DiscoveryPoints() const {
    if (!progressive_ || majorant_ != state_->initial_majorant()) return 0;
    const uint32_t k = state_->discovery_points();
    const float share = state_->settings().discovery_share;
    if (k == 0 || (share < 1.f && !(Unit(Mix(discovery_key_ ^ 0x9e37ull)) < share)))
      return 0;
    return k;
  }
  float DiscoveryPoint(uint32_t i, uint32_t k) const {
    const uint64_t h = Mix(discovery_key_ ^ Mix(uint64_t(segment_index_) << 20 ^ i));
    const float u = (float(i) + Unit(h)) / float(k);
    return u < 1.f ? u : 0.99999994f;
  }

  // The probe decision for the last segment (see the top of this file):
  // true and *u = the point's position in [0, 1) along the segment if it is
  // to be probed. Deterministic in (ray, segment index, pass).
  bool ProbeDecision(float *u) const {
    if (!progressive_ || majorant_ != state_->initial_majorant()) return false;
    const float p = state_->probe_probability();
    if (!(p > 0.f)) return false;
    uint64_t h = Mix(probe_key_ ^ (uint64_t(segment_index_) * 0xd1b54a32d192ed03ull));
    if (p < 1.f) {
      if (Unit(h) >= p) return false;
      h = Mix(h);
    }
    *u = Unit(h);
    return true;
  }

  ProgressiveMajorants *state() const { return state_; }

 private:
  static uint64_t Mix(uint64_t x) {  // splitmix64's finaliser
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  }
  static float Unit(uint64_t h) {  // 24 bits -> [0, 1)
    return float(h >> 40) * (1.f / 16777216.f);
  }
  static uint64_t ProbeKey(const float o[3], const float d[3], uint64_t pass) {
    uint64_t h = Mix(pass);
    for (int i = 0; i < 3; ++i) {
      uint32_t bo, bd;
      std::memcpy(&bo, &o[i], 4);
      std::memcpy(&bd, &d[i], 4);
      h = Mix(h ^ ((uint64_t(bo) << 32) | bd));
    }
    return h;
  }


  StockIterator stock_{};
  SegmentIterator<Spectrum, N> pnt_{};
  pnt_recorder *recorder_ = nullptr;
  ProgressiveMajorants *state_ = nullptr;
  double length_scale_ = 1.0;  // |direction|
  uint64_t probe_key_ = 0;
  uint64_t discovery_key_ = 0;
  uint32_t segment_index_ = 0;
  uint32_t cell_ = 0;
  float majorant_ = 0.f;
  bool progressive_ = false;
};

// The clamp + record step of SampleT_maj: a no-op for stock iterators...
template <typename Iterator, typename Spectrum>
void ClampAndRecord(const Iterator &, Spectrum &, Spectrum &, const Spectrum &) {}

// Stock density evaluations of the media that can be progressive, counted
// only when the environment variable PNT_PBRT_COUNT_STOCK is set (read once;
// otherwise one predictable branch): how stock's cost per sample is measured
// (printed by PrintStats). Never changes an image.
struct StockCounter {
  static bool enabled() {
    static const bool on = std::getenv("PNT_PBRT_COUNT_STOCK") != nullptr;
    return on;
  }
  static std::atomic<uint64_t> &count() {
    static std::atomic<uint64_t> n{0};
    return n;
  }
};

// ...and, for a progressive medium, clamps the point's coefficients to the
// segment's majorant (albedo kept) and records the excess.
template <typename StockIterator, int N, typename Spectrum>
void ClampAndRecord(const ProgressiveIterator<StockIterator, N> &it,
                    Spectrum &sigma_a, Spectrum &sigma_s,
                    const Spectrum &sigma_maj) {
  if (it.progressive())
    ClampScattering<N>(it.recorder(), it.cell(), it.majorant(), sigma_maj,
                       sigma_a, sigma_s);
  else if (StockCounter::enabled())
    StockCounter::count().fetch_add(1, std::memory_order_relaxed);
}

// The discovery probe of SampleT_maj, once per segment it visits: a no-op for
// stock iterators...
template <typename Iterator, typename Segment, typename SamplePoint>
void Probe(const Iterator &, const Segment &, SamplePoint &&) {}

// ...and, for a progressive medium, maybe one density evaluation at a point
// of `segment` (tMin, tMax, sigma_maj: the segment Next() just returned):
// sample_point(t) returns pbrt's MediumProperties at ray(t). Recorded only.
// In a discovery wave: the segment's stratified discovery points instead.
template <typename StockIterator, int N, typename Segment, typename SamplePoint>
void ProbeAt(const ProgressiveIterator<StockIterator, N> &it,
             const Segment &segment, SamplePoint &sample_point, float u);

template <typename StockIterator, int N, typename Segment, typename SamplePoint>
void Probe(const ProgressiveIterator<StockIterator, N> &it,
           const Segment &segment, SamplePoint &&sample_point) {
  if (const uint32_t k = it.DiscoveryPoints()) {
    for (uint32_t i = 0; i < k; ++i)
      ProbeAt(it, segment, sample_point, it.DiscoveryPoint(i, k));
    return;
  }
  float u;
  if (it.ProbeDecision(&u)) ProbeAt(it, segment, sample_point, u);
}

// One recorded-only evaluation at position u in [0, 1) of `segment`.
template <typename StockIterator, int N, typename Segment, typename SamplePoint>
void ProbeAt(const ProgressiveIterator<StockIterator, N> &it,
             const Segment &segment, SamplePoint &sample_point, float u) {
  float t = float(segment.tMin) + u * (float(segment.tMax) - float(segment.tMin));
  if (!(t < float(segment.tMax))) t = float(segment.tMin);  // rounding, infinite
  if (!std::isfinite(t)) return;
  auto mp = sample_point(t);
  auto sigma_a = mp.sigma_a, sigma_s = mp.sigma_s;
  // Measured like a tentative point (largest ratio over the wavelengths),
  // against the segment's majorant; no recorder: nothing counted or clamped.
  const float density = ClampScattering<N>(nullptr, it.cell(), it.majorant(),
                                           segment.sigma_maj, sigma_a, sigma_s);
  pnt_recorder_record(it.recorder(), it.cell(), density);
  it.state()->CountProbe(density > it.majorant());
}

// For pbrt's type-erased Medium::SampleRay (a TaggedPointer over the stock
// iterator types): the stock iterator type of a medium's MajorantIterator,
// and the stock iterator itself.
template <typename Iterator>
struct StockOf {
  using type = Iterator;
  static const Iterator &get(const Iterator &it) { return it; }
};
template <typename S, int N>
struct StockOf<ProgressiveIterator<S, N>> {
  using type = S;
  static const S &get(const ProgressiveIterator<S, N> &it) { return it.stock(); }
};
template <typename Iterator>
using StockIterator = typename StockOf<Iterator>::type;
template <typename Iterator>
const StockIterator<Iterator> &Stock(const Iterator &it) {
  return StockOf<Iterator>::get(it);
}

// ---- Hooks for pbrt's integrators and cleanup -------------------------------
// Before each sample wave of an spp-sample render: 0 for an image wave, else
// the sample-index offset of a learning wave (learning.hpp).
inline int BeginWave(int spp) { return Registry::Global().BeginWave(spp); }

// Per sample: false during a learning wave (drop the film's AddSample).
inline bool FilmTakesSamples() { return Registry::Global().FilmTakesSamples(); }

// Pass boundary (between sample waves, after the ParallelFor returned);
// `samples` per pixel of the wave just rendered (0: unknown, no learning).
// A failure (out of memory) loses nothing: the next boundary retries.
inline void EndPass(int samples = 0) { (void)Registry::Global().EndPassAll(samples); }

// Prints the per-pass statistics of every progressive medium (with --stats).
inline void PrintStats(std::FILE *out) {
  if (StockCounter::enabled())
    std::fprintf(out, "pnt stock density evaluations: %llu\n",
                 static_cast<unsigned long long>(StockCounter::count().load()));
  if (Registry::Global().size() == 0) return;
  std::fputs(Registry::Global().Report().c_str(), out);
}

// Saves the grids that asked for it beside the image; prints failures.
inline void SaveLearned(const std::string &image_filename) {
  std::string errors = Registry::Global().SaveAll(image_filename);
  if (!errors.empty()) std::fprintf(stderr, "pnt: %s", errors.c_str());
}

}  // namespace pbrt
}  // namespace pnt

#endif  // PNT_PBRT_MEDIUM_HPP
