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
// Pass boundary: the integrator calls EndPass() between sample waves (after
// its ParallelFor returned); PrintStats() and SaveLearned() at the end.
#ifndef PNT_PBRT_MEDIUM_HPP
#define PNT_PBRT_MEDIUM_HPP

#include "clamp.hpp"
#include "progressive.hpp"
#include "segment_iterator.hpp"

#include <cstdio>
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
    recorder_ = state->LocalRecorder();
    pnt_ = SegmentIterator<Spectrum, N>(state->grid().get(), o, d, tMin, tMax,
                                        sigma_t);
  }

  Optional Next() {
    if (!progressive_) return stock_.Next();
    auto s = pnt_.Next();
    if (!s) return Optional();
    cell_ = s->cell;
    majorant_ = s->majorant;
    return Optional(Segment{s->tMin, s->tMax, s->sigma_maj});
  }

  bool progressive() const { return progressive_; }
  pnt_recorder *recorder() const { return recorder_; }
  uint32_t cell() const { return cell_; }        // of the last segment
  float majorant() const { return majorant_; }   // of the last segment
  const StockIterator &stock() const { return stock_; }

 private:
  StockIterator stock_{};
  SegmentIterator<Spectrum, N> pnt_{};
  pnt_recorder *recorder_ = nullptr;
  uint32_t cell_ = 0;
  float majorant_ = 0.f;
  bool progressive_ = false;
};

// The clamp + record step of SampleT_maj: a no-op for stock iterators...
template <typename Iterator, typename Spectrum>
void ClampAndRecord(const Iterator &, Spectrum &, Spectrum &, const Spectrum &) {}

// ...and, for a progressive medium, clamps the point's coefficients to the
// segment's majorant (albedo kept) and records the excess.
template <typename StockIterator, int N, typename Spectrum>
void ClampAndRecord(const ProgressiveIterator<StockIterator, N> &it,
                    Spectrum &sigma_a, Spectrum &sigma_s,
                    const Spectrum &sigma_maj) {
  if (it.progressive())
    ClampScattering<N>(it.recorder(), it.cell(), it.majorant(), sigma_maj,
                       sigma_a, sigma_s);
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
// Pass boundary (between sample waves, after the ParallelFor returned).
// A failure (out of memory) loses nothing: the next boundary retries.
inline void EndPass() { (void)Registry::Global().EndPassAll(); }

// Prints the per-pass statistics of every progressive medium (with --stats).
inline void PrintStats(std::FILE *out) {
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
