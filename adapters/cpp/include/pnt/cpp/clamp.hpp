// SPDX-License-Identifier: Apache-2.0
// clamp.hpp — clamp a renderer's scattering coefficients (sigma_a, sigma_s
// per wavelength, pbrt-style) to a cell's majorant and record the excess.
//
// A null-scattering tracker samples tentative points with sigma_maj and
// needs sigma_a + sigma_s <= sigma_maj at every wavelength. When a point
// exceeds it, ClampScattering scales sigma_a and sigma_s by ONE common factor
// so that the extinction just reaches the majorant: the albedo
// sigma_s / sigma_t is kept at every wavelength (the clamped medium scatters
// like the true one, only less densely), and the density seen is recorded in
// the calling thread's recorder so the pass boundary can raise the cell.
//
// Which wavelength measures the excess: the one with the LARGEST ratio
// sigma_t[i] / sigma_maj[i]. Scaling by that ratio bounds every wavelength,
// so no null density (sigma_maj - sigma_t) is ever negative, also in the
// spectral-MIS weights of pbrt's volpath that use all wavelengths. For media
// whose spectral shape does not vary in space (pbrt's uniformgrid, nanovdb,
// cloud: sigma_t = d(x) * sigma_t(lambda)) every wavelength has the same
// ratio, so this equals measuring at the first (hero) wavelength that pbrt
// samples distances with; the recorded value is then exactly d(x).
// Wavelengths with sigma_maj[i] <= 0 cannot be bounded and are not measured.
//
// Invalid coefficients (NaN, negative or infinite extinction) make the point empty
// (sigma_a = sigma_s = 0) and are counted as invalid by the recorder.
#ifndef PNT_CPP_CLAMP_HPP
#define PNT_CPP_CLAMP_HPP

#include "spectrum.hpp"

#include <pnt/pnt.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pnt {

// Clamps (sigma_a, sigma_s) in place against sigma_maj (= sigma_t(lambda) *
// majorant, the segment's majorant) of `cell`. `majorant` is the cell's
// density majorant. Returns the density the point was found to have
// (majorant * largest ratio; NaN for invalid input). `recorder` may be null:
// the point is then clamped but nothing is recorded or counted.
template <int N, typename Spectrum>
float ClampScattering(pnt_recorder *recorder, uint32_t cell, float majorant,
                      const Spectrum &sigma_maj, Spectrum &sigma_a,
                      Spectrum &sigma_s) {
  float ratio = 0.f;
  bool invalid = false;
  for (int i = 0; i < N; ++i) {
    const float t = static_cast<float>(Channel(sigma_a, i)) +
                    static_cast<float>(Channel(sigma_s, i));
    const float m = static_cast<float>(Channel(sigma_maj, i));
    if (!(t >= 0.f)) invalid = true;  // negative or NaN extinction
    if (m > 0.f) ratio = std::max(ratio, t / m);
  }
  if (!std::isfinite(ratio)) invalid = true;  // +Inf extinction
  const float density = invalid ? NAN : majorant * ratio;
  const float clamped = recorder != nullptr
                            ? pnt_clamp(recorder, cell, density)
                            : (invalid ? 0.f : std::min(density, majorant));
  if (!(clamped > 0.f)) {
    if (density != 0.f) {  // invalid, or nothing left: the point is empty
      for (int i = 0; i < N; ++i) {
        Channel(sigma_a, i) = 0;
        Channel(sigma_s, i) = 0;
      }
    }
  } else if (clamped < density) {
    const float scale = clamped / density;  // = 1 / ratio: keeps the albedo
    for (int i = 0; i < N; ++i) {
      Channel(sigma_a, i) *= scale;
      Channel(sigma_s, i) *= scale;
    }
  }
  return density;
}

}  // namespace pnt

#endif  // PNT_CPP_CLAMP_HPP
