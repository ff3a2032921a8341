// SPDX-License-Identifier: Apache-2.0
// spectrum.hpp — the little pnt's C++ layer needs from a renderer's
// spectrum type: per-wavelength access. Works with pbrt-v4's SampledSpectrum
// (or any type with operator[](int)), std::array, and plain float/double for
// a single (grey) wavelength.
#ifndef PNT_CPP_SPECTRUM_HPP
#define PNT_CPP_SPECTRUM_HPP

#include <type_traits>

namespace pnt {

// Wavelength i of a spectrum; a scalar is its own only wavelength.
template <typename Spectrum>
decltype(auto) Channel(Spectrum &s, int i) {
  if constexpr (std::is_arithmetic_v<std::remove_const_t<Spectrum>>) {
    (void)i;
    return (s);
  } else {
    return (s[i]);
  }
}

}  // namespace pnt

#endif  // PNT_CPP_SPECTRUM_HPP
