// SPDX-License-Identifier: Apache-2.0
// segment_iterator.hpp — majorant segments along a ray, shaped like pbrt-v4's
// RayMajorantIterator: Next() returns an optional segment with tMin, tMax
// and sigma_maj (= sigma_t * the cell's density majorant, per wavelength),
// plus what pbrt's segments lack and the clamp needs: the cell and its
// scalar (density) majorant.
//
// The pnt grid holds majorants of the *density* d(x); a medium's extinction
// is sigma_t(x, lambda) = d(x) * sigma_t(lambda). That is how pbrt-v4's
// uniformgrid, nanovdb and cloud media are built, so one grid serves every
// wavelength sample.
//
// Lives on the stack (no heap); the grid must not change while it is used.
#ifndef PNT_PBRT_SEGMENT_ITERATOR_HPP
#define PNT_PBRT_SEGMENT_ITERATOR_HPP

#include <pnt/cpp/spectrum.hpp>

#include <pnt/pnt.h>

#include <cstdint>
#include <optional>

namespace pnt {

template <typename Spectrum>
struct MajorantSegment {
  float tMin, tMax;    // ray parameters, tMin < tMax
  Spectrum sigma_maj;  // sigma_t(lambda) * majorant, per wavelength
  float majorant;      // the cell's density majorant
  uint32_t cell;       // pnt_grid.h cell index
};

// N: the number of wavelengths in Spectrum (pbrt: NSpectrumSamples).
template <typename Spectrum, int N>
class SegmentIterator {
 public:
  // Yields nothing.
  SegmentIterator() = default;

  // Walks origin + t * direction, t in [tMin, tMax], in the grid's space.
  // Invalid input (NaN, tMax < tMin) yields nothing, like a missed box.
  SegmentIterator(const pnt_grid *grid, const float origin[3],
                  const float direction[3], float tMin, float tMax,
                  const Spectrum &sigma_t)
      : sigma_t_(sigma_t) {
    valid_ = pnt_segment_iterator_init(&it_, grid, origin, direction, tMin,
                                       tMax) == PNT_OK;
  }

  std::optional<MajorantSegment<Spectrum>> Next() {
    pnt_segment s;
    if (!valid_ || !pnt_segment_iterator_next(&it_, &s)) return std::nullopt;
    Spectrum sigma_maj = sigma_t_;
    for (int i = 0; i < N; ++i) Channel(sigma_maj, i) *= s.majorant;
    return MajorantSegment<Spectrum>{s.t0, s.t1, sigma_maj, s.majorant,
                                     s.cell};
  }

 private:
  pnt_segment_iterator it_{};
  Spectrum sigma_t_{};
  bool valid_ = false;
};

}  // namespace pnt

#endif  // PNT_PBRT_SEGMENT_ITERATOR_HPP
