// SPDX-License-Identifier: Apache-2.0
// ClampScattering: scales sigma_a and sigma_s together, keeps the albedo,
// bounds every wavelength, records the density for the pass boundary.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

using namespace pnt_test;

namespace {

struct Fixture {
  pnt::Grid grid;
  pnt::Recorder rec;
  Fixture(float initial) {
    EXPECT_EQ(pnt::Grid::Create(UnitDesc(2, initial), &grid), PNT_OK);
    EXPECT_EQ(pnt::Recorder::Create(grid.get(), &rec), PNT_OK);
  }
};

}  // namespace

TEST(PbrtClamp, BelowMajorantIsUnchangedAndCounted) {
  Fixture f(1.f);
  const Spectrum4 sigma_t = Spec(1.f, 2.f, 0.5f, 1.f);  // per unit density
  Spectrum4 sa = Spec(0.2f, 0.4f, 0.1f, 0.2f), ss = Spec(0.3f, 0.6f, 0.15f, 0.3f);
  Spectrum4 maj = sigma_t;  // density majorant 1
  float d = pnt::ClampScattering<4>(f.rec.get(), 0, 1.f, maj, sa, ss);
  EXPECT_FLOAT_EQ(d, 0.5f);
  EXPECT_FLOAT_EQ(sa[1], 0.4f);
  EXPECT_FLOAT_EQ(ss[2], 0.15f);
  EXPECT_EQ(f.rec.counts().evaluations, 1u);
  EXPECT_EQ(f.rec.counts().clamps, 0u);
}

TEST(PbrtClamp, ExcessScalesBothKeepsAlbedoAndRecordsDensity) {
  Fixture f(0.5f);
  const float density = 3.f;
  const float albedo[4] = {0.9f, 0.5f, 0.1f, 0.7f};
  const float sigma_t[4] = {1.f, 2.f, 0.5f, 1.5f};
  Spectrum4 sa, ss, maj;
  for (int i = 0; i < 4; ++i) {
    ss[i] = density * sigma_t[i] * albedo[i];
    sa[i] = density * sigma_t[i] * (1 - albedo[i]);
    maj[i] = sigma_t[i] * 0.5f;
  }
  float d = pnt::ClampScattering<4>(f.rec.get(), 5, 0.5f, maj, sa, ss);
  EXPECT_NEAR(d, density, 1e-5f);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(sa[i] + ss[i], maj[i], 1e-6f) << i;        // reaches it
    EXPECT_NEAR(ss[i] / (sa[i] + ss[i]), albedo[i], 1e-6f) << i;  // albedo
  }
  EXPECT_EQ(f.rec.counts().clamps, 1u);
  EXPECT_NEAR(pnt_recorder_max_density(f.rec.get(), 5), density, 1e-5f);
}

TEST(PbrtClamp, LargestRatioWavelengthBoundsEveryWavelength) {
  // Spatially varying spectral shape: wavelength 2 exceeds most.
  Fixture f(1.f);
  Spectrum4 maj = Spec(1.f, 1.f, 1.f, 1.f);
  Spectrum4 sa = Spec(0.5f, 1.0f, 2.0f, 0.2f), ss = Spec(0.5f, 0.5f, 2.0f, 0.2f);
  float d = pnt::ClampScattering<4>(f.rec.get(), 0, 1.f, maj, sa, ss);
  EXPECT_NEAR(d, 4.f, 1e-6f);  // ratio of wavelength 2
  for (int i = 0; i < 4; ++i) EXPECT_LE(sa[i] + ss[i], maj[i] * (1 + 1e-6f));
  EXPECT_NEAR(sa[2] + ss[2], 1.f, 1e-6f);
  EXPECT_NEAR(sa[0] + ss[0], 0.25f, 1e-6f);  // all scaled by 1/4
  // Measuring at the first wavelength only would have left wavelength 2
  // at 4x its majorant: a negative null density.
}

TEST(PbrtClamp, ScalarAndStdArraySpectra) {
  Fixture f(1.f);
  float sa = 2.f, ss = 2.f;
  const float maj = 2.f;  // sigma_t per density 2, majorant 1
  EXPECT_NEAR(pnt::ClampScattering<1>(f.rec.get(), 0, 1.f, maj, sa, ss), 2.f,
              1e-6f);
  EXPECT_FLOAT_EQ(sa + ss, 2.f);
  EXPECT_FLOAT_EQ(sa, ss);

  std::array<double, 3> a{1, 1, 1}, s{3, 3, 3}, m{2, 2, 2};
  pnt::ClampScattering<3>(f.rec.get(), 1, 1.f, m, a, s);
  EXPECT_NEAR(a[0] + s[0], 2.0, 1e-6);
  EXPECT_NEAR(s[2] / (a[2] + s[2]), 0.75, 1e-6);
}

TEST(PbrtClamp, InvalidCoefficientsBecomeEmptyAndCountAsInvalid) {
  Fixture f(1.f);
  Spectrum4 maj = Spec(1.f, 1.f, 1.f, 1.f);
  Spectrum4 sa = Spec(NAN, 0.1f, 0.1f, 0.1f), ss = Spec(0.1f, 0.1f, 0.1f, 0.1f);
  pnt::ClampScattering<4>(f.rec.get(), 0, 1.f, maj, sa, ss);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(sa[i] + ss[i], 0.f);
  Spectrum4 na = Spec(-1.f, -1.f, -1.f, -1.f), ns = Spec(0.f, 0.f, 0.f, 0.f);
  pnt::ClampScattering<4>(f.rec.get(), 0, 1.f, maj, na, ns);
  EXPECT_EQ(na[0], 0.f);
  Spectrum4 ia = Spec(INFINITY, 0.f, 0.f, 0.f), is = Spec(0.f, 0.f, 0.f, 0.f);
  pnt::ClampScattering<4>(f.rec.get(), 0, 1.f, maj, ia, is);
  EXPECT_EQ(ia[0], 0.f);
  EXPECT_EQ(f.rec.counts().invalid, 3u);
  EXPECT_EQ(pnt_recorder_exceeded_cells(f.rec.get()), 0u);  // never recorded
}

TEST(PbrtClamp, NullRecorderStillClamps) {
  Spectrum4 maj = Spec(1.f, 1.f, 1.f, 1.f);
  Spectrum4 sa = Spec(1.f, 1.f, 1.f, 1.f), ss = Spec(1.f, 1.f, 1.f, 1.f);
  pnt::ClampScattering<4>(nullptr, 0, 1.f, maj, sa, ss);
  EXPECT_NEAR(sa[3] + ss[3], 1.f, 1e-6f);
}
