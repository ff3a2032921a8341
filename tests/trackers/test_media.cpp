// SPDX-License-Identifier: Apache-2.0
// Unit tests of the test media: closed-form optical depths and clamped
// depths against an independent composite Gauss-Legendre quadrature of the
// float density, box maxima against dense sampling, and input checks.
#include "tracker_test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <string>

namespace {

// Slab clip of origin + t d to the unit box (test-side, independent).
bool clip_unit(const TestRay &r, double &a, double &b) {
  a = r.t0;
  b = r.t1;
  for (int k = 0; k < 3; ++k) {
    if (r.d[k] == 0.0f) {
      if (r.o[k] < 0.0f || r.o[k] > 1.0f) return false;
      continue;
    }
    double ta = (0.0 - r.o[k]) / r.d[k], tb = (1.0 - r.o[k]) / r.d[k];
    if (ta > tb) std::swap(ta, tb);
    a = std::max(a, ta);
    b = std::min(b, tb);
  }
  return a < b;
}

// Composite 3-point Gauss-Legendre over `pieces` pieces of min(mu, cap).
double brute_depth(const pnt_medium &m, const TestRay &r, double cap, int pieces = 4000) {
  double a, b;
  if (!clip_unit(r, a, b)) return 0.0;
  static const double x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
  static const double w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  const double h = (b - a) / pieces;
  double sum = 0.0;
  for (int i = 0; i < pieces; ++i) {
    const double c = a + (i + 0.5) * h;
    for (int j = 0; j < 3; ++j) {
      const double t = c + 0.5 * h * x[j];
      const float p[3] = {float(r.o[0] + t * r.d[0]), float(r.o[1] + t * r.d[1]),
                          float(r.o[2] + t * r.d[2])};
      double v = pnt_medium_density(&m, p);
      if (cap >= 0.0) v = std::min(v, cap);
      sum += 0.5 * h * w[j] * v;
    }
  }
  return sum;
}

// How far below the maximum the best of a lattice of samples (spacing s,
// faces and corners included) can be: first order (Lipschitz) for the
// multilinear voxels; second order (K >= the most negative curvature, a/s^2
// per Gaussian, |A| |k|^2 for the sine) for the smooth media,
// whose maximum on a box face/edge has zero tangential gradient.
double sampling_slack(const pnt_medium &m, double s) {
  switch (m.kind) {
  case PNT_MEDIUM_GAUSSIANS: {
    double K = 0.0;
    for (uint32_t j = 0; j < m.gaussian_count; ++j)
      K += m.gaussians[j].amplitude / (m.gaussians[j].sigma * m.gaussians[j].sigma);
    return 0.5 * K * 0.75 * s * s;
  }
  case PNT_MEDIUM_SINE: {
    double k2 = 0.0;
    for (int k = 0; k < 3; ++k) k2 += m.sine_wavevector[k] * m.sine_wavevector[k];
    return 0.5 * std::fabs(m.sine_amplitude) * k2 * 0.75 * s * s;
  }
  case PNT_MEDIUM_VOXELS: {
    const uint32_t n = m.voxel_res[0];
    double lip = 0.0;
    for (uint32_t i = 0; i + 1 < n * n * n; ++i)
      lip = std::max(lip, double(std::fabs(m.voxels[i + 1] - m.voxels[i])));
    for (uint32_t i = 0; i + n < n * n * n; ++i)
      lip = std::max(lip, double(std::fabs(m.voxels[i + n] - m.voxels[i])));
    for (uint32_t i = 0; i + n * n < n * n * n; ++i)
      lip = std::max(lip, double(std::fabs(m.voxels[i + n * n] - m.voxels[i])));
    return lip * (n - 1) * 1.5 * s;
  }
  default:
    return 0.0;
  }
}

class EveryMedium : public ::testing::TestWithParam<int> {};

TEST_P(EveryMedium, OpticalDepthMatchesQuadrature) {
  Medium med(GetParam());
  ASSERT_EQ(pnt_medium_validate(&med.m), PNT_OK);
  auto rays = make_rays(med.m, 24, 1000 + GetParam());
  for (const auto &r : rays) {
    double tau;
    pnt_medium_accuracy how;
    ASSERT_EQ(pnt_medium_optical_depth(&med.m, r.o, r.d, r.t0, r.t1, &tau, &how), PNT_OK);
    const double ref = brute_depth(med.m, r, -1.0);
    EXPECT_NEAR(tau, ref, 2e-5 * ref + 1e-6) << pnt_medium_kind_name(med.m.kind);
    if (med.m.kind == PNT_MEDIUM_CLOUD && ref > 0.0) {
      EXPECT_EQ(how, PNT_MEDIUM_QUADRATURE);
    } else if (med.m.kind != PNT_MEDIUM_CLOUD) {
      EXPECT_EQ(how, PNT_MEDIUM_EXACT);
    }
  }
}

TEST_P(EveryMedium, ClampedDepthMatchesQuadrature) {
  Medium med(GetParam());
  auto rays = make_rays(med.m, 12, 2000 + GetParam());
  for (double cap : {0.3, 1.1, 2.5, 100.0}) {
    for (const auto &r : rays) {
      double tau, plain;
      ASSERT_EQ(pnt_medium_clamped_depth(&med.m, r.o, r.d, r.t0, r.t1, cap, &tau, nullptr),
                PNT_OK);
      const double ref = brute_depth(med.m, r, cap);
      EXPECT_NEAR(tau, ref, 2e-5 * ref + 1e-6)
          << pnt_medium_kind_name(med.m.kind) << " cap " << cap;
      pnt_medium_optical_depth(&med.m, r.o, r.d, r.t0, r.t1, &plain, nullptr);
      EXPECT_LE(tau, plain * (1 + 1e-9) + 1e-12);
    }
  }
}

TEST_P(EveryMedium, BoxMaxBoundsAndMatchesDenseSampling) {
  Medium med(GetParam());
  InputRng rng(3000 + GetParam());
  for (int box = 0; box < 40; ++box) {
    float lo[3], hi[3];
    const double size = box < 20 ? 1.0 / 16 : 0.1 + 0.4 * rng.uniform();
    for (int k = 0; k < 3; ++k) {
      lo[k] = float(rng.uniform() * (1.0 - size));
      hi[k] = float(lo[k] + size);
    }
    float mx;
    pnt_medium_accuracy how;
    ASSERT_EQ(pnt_medium_box_max(&med.m, lo, hi, &mx, &how), PNT_OK);
    const int n = 17;
    double sampled = 0.0;
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const int i[3] = {x, y, z};
          float p[3];
          for (int k = 0; k < 3; ++k) p[k] = lo[k] + (hi[k] - lo[k]) * float(i[k]) / (n - 1);
          sampled = std::max(sampled, double(pnt_medium_density(&med.m, p)));
        }
    if (how == PNT_MEDIUM_ESTIMATE) {
      EXPECT_EQ(med.m.kind, PNT_MEDIUM_CLOUD);
      continue;  // nobody knows the cloud's maximum
    }
    EXPECT_LE(sampled, mx * (1 + 1e-6) + 1e-6) << pnt_medium_kind_name(med.m.kind);
    // Exact (or 1e-6-tight) maxima are approached by dense sampling within
    // what the density's smoothness allows between samples.
    const double spacing = size / (n - 1);
    EXPECT_GE(sampled, mx - sampling_slack(med.m, spacing) - 1e-5)
        << pnt_medium_kind_name(med.m.kind);
  }
}

INSTANTIATE_TEST_SUITE_P(Standard, EveryMedium, ::testing::Range(0, PNT_MEDIUM_STANDARD_COUNT));

TEST(Media, SingleGaussianMaxIsExactAtTheClosestPoint) {
  pnt_medium m{};
  m.kind = PNT_MEDIUM_GAUSSIANS;
  for (int k = 0; k < 3; ++k) m.box_max[k] = 1.0f;
  m.gaussian_count = 1;
  m.gaussians[0] = {{0.2f, 0.5f, 0.5f}, 0.1f, 3.0f};
  const float lo[3] = {0.5f, 0.4f, 0.4f}, hi[3] = {0.6f, 0.6f, 0.6f};
  float mx;
  pnt_medium_accuracy how;
  ASSERT_EQ(pnt_medium_box_max(&m, lo, hi, &mx, &how), PNT_OK);
  EXPECT_EQ(how, PNT_MEDIUM_EXACT);
  const float p[3] = {0.5f, 0.5f, 0.5f};
  EXPECT_NEAR(mx, pnt_medium_density(&m, p), 1e-6);
}

TEST(Media, VoxelMaxInsideOneLatticeCellIsAtTheBoxCorners) {
  // Inside one lattice cell the maximum of a trilinear function over a small
  // box is at a corner of that box, below the node maximum.
  Medium med(4);
  const float lo[3] = {0.51f, 0.52f, 0.53f}, hi[3] = {0.53f, 0.54f, 0.55f};
  float mx;
  ASSERT_EQ(pnt_medium_box_max(&med.m, lo, hi, &mx, nullptr), PNT_OK);
  double corner = 0.0;
  for (int c = 0; c < 8; ++c) {
    const float p[3] = {(c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]};
    corner = std::max(corner, double(pnt_medium_density(&med.m, p)));
  }
  EXPECT_NEAR(mx, corner, 1e-5);
}

TEST(Media, OracleGridBoundsEveryCell) {
  for (int i = 0; i < PNT_MEDIUM_STANDARD_COUNT - 1; ++i) {
    Medium med(i);
    Grid g = unit_grid(8, 0.01f);
    pnt_medium_accuracy how;
    ASSERT_EQ(pnt_medium_fill_oracle_grid(&med.m, g.get(), 1e-5f, 1e-3f, &how), PNT_OK);
    EXPECT_NE(how, PNT_MEDIUM_ESTIMATE);
    InputRng rng(77 + i);
    for (int s = 0; s < 20000; ++s) {
      const float p[3] = {float(rng.uniform()), float(rng.uniform()), float(rng.uniform())};
      uint32_t cell;
      ASSERT_EQ(pnt_grid_cell_of_point(g.get(), p, &cell), PNT_OK);
      ASSERT_LE(pnt_medium_density(&med.m, p), pnt_grid_majorant(g.get(), cell));
    }
  }
}

TEST(Media, GridClampedDepthWithHighMajorantsIsTheOpticalDepth) {
  Medium med(2);
  Grid g = unit_grid(4, 1000.0f);
  for (const auto &r : make_rays(med.m, 8, 5)) {
    double tau;
    ASSERT_EQ(pnt_medium_grid_clamped_depth(&med.m, g.get(), r.o, r.d, r.t0, r.t1, &tau, nullptr),
              PNT_OK);
    EXPECT_NEAR(tau, r.tau, 1e-7 * r.tau + 1e-9);
  }
}

TEST(Media, BadInputIsRejectedWithAMessage) {
  EXPECT_EQ(pnt_medium_validate(nullptr), PNT_ERROR_INVALID_ARGUMENT);
  Medium ramp(1);
  ramp.m.ramp_base = 0.1f;  // the -0.5 z slope now goes below zero
  EXPECT_EQ(pnt_medium_validate(&ramp.m), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_STRNE(pnt_last_error_message(), "");
  Medium sine(3);
  sine.m.sine_mean = 1.0f;
  EXPECT_EQ(pnt_medium_validate(&sine.m), PNT_ERROR_INVALID_ARGUMENT);
  Medium vox(4);
  vox.m.voxels = nullptr;
  EXPECT_EQ(pnt_medium_validate(&vox.m), PNT_ERROR_INVALID_ARGUMENT);
  Medium cloud(5);
  cloud.m.cloud_octaves = 0;
  EXPECT_EQ(pnt_medium_validate(&cloud.m), PNT_ERROR_INVALID_ARGUMENT);
  Medium box(0);
  box.m.box_max[1] = box.m.box_min[1];
  EXPECT_EQ(pnt_medium_validate(&box.m), PNT_ERROR_INVALID_ARGUMENT);
  Medium ok(0);
  const float o[3] = {0, 0, NAN}, d[3] = {1, 0, 0};
  double tau = 7;
  EXPECT_EQ(pnt_medium_optical_depth(&ok.m, o, d, 0, 1, &tau, nullptr), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(tau, 0.0);
  const float o2[3] = {0, 0, 0};
  EXPECT_EQ(pnt_medium_optical_depth(&ok.m, o2, d, 1, 0, &tau, nullptr), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_medium_clamped_depth(&ok.m, o2, d, 0, 1, -1.0, &tau, nullptr),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_medium_standard(PNT_MEDIUM_STANDARD_COUNT, &ok.m, nullptr), PNT_ERROR_INVALID_ARGUMENT);
  pnt_medium v{};
  EXPECT_EQ(pnt_medium_standard(4, &v, nullptr), PNT_ERROR_INVALID_ARGUMENT);
}

TEST(Media, DensityIsZeroOutsideTheBoxAndNonNegative) {
  for (int i = 0; i < PNT_MEDIUM_STANDARD_COUNT; ++i) {
    Medium med(i);
    const float out[3] = {1.01f, 0.5f, 0.5f};
    EXPECT_EQ(pnt_medium_density(&med.m, out), 0.0f);
    InputRng rng(9);
    for (int s = 0; s < 5000; ++s) {
      const float p[3] = {float(rng.uniform()), float(rng.uniform()), float(rng.uniform())};
      const float v = pnt_medium_density(&med.m, p);
      ASSERT_TRUE(v >= 0.0f && std::isfinite(v));
    }
  }
}

}  // namespace

// A cloud frequency far beyond float detail (the scene's "float frequency"
// 1e30) is rejected by validation, and the noise itself stays defined (no
// float-to-int overflow: UBSan's float-cast-overflow runs this in CI) for
// huge, infinite and NaN lattice coordinates.
TEST(Media, CloudFrequencyBoundAndNoiseForHugeInputs) {
  Medium cloud(5);
  ASSERT_EQ(pnt_medium_validate(&cloud.m), PNT_OK);
  cloud.m.cloud_frequency = 1e30f;
  EXPECT_EQ(pnt_medium_validate(&cloud.m), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pnt_last_error_message()).find("frequency"), std::string::npos);
  cloud.m.cloud_frequency = 1e6f;  // 1e6 x box 1 x 2^(octaves-1) > 2^22
  EXPECT_EQ(pnt_medium_validate(&cloud.m), PNT_ERROR_INVALID_ARGUMENT);
  const float huge[] = {3e9f, -3e9f, 1e30f, -FLT_MAX, INFINITY, -INFINITY, NAN};
  for (float h : huge) {
    const float q[3] = {h, 0.5f, -h};
    EXPECT_TRUE(std::isfinite(pnt_medium_noise(q, 3))) << h;
  }
  cloud.m.cloud_frequency = 1e30f;  // evaluating anyway is defined too
  const float p[3] = {0.3f, 0.4f, 0.5f};
  EXPECT_TRUE(std::isfinite(pnt_medium_density(&cloud.m, p)));
}
