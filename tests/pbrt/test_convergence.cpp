// SPDX-License-Identifier: Apache-2.0
// Statistical end-to-end check of the adapter's pieces as pbrt's SampleT_maj
// uses them (segments + ClampScattering + pass boundaries), with ratio
// tracking of a known transmittance from a far-too-low start (0.01).
//
// Density along the ray d(x) = 2 + 1.5 sin(6 pi x), x in [0,1]: the integral
// is exactly 2, so T = exp(-2). Once a pass had no clamp the grid bounds the
// density on this ray and every later pass is unbiased: their mean must lie
// within 4 standard errors of T. The first (clamped) pass must be far above
// T, which shows the test can see a bias of the clamped estimator.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pnt_test;

namespace {

constexpr double kPi = 3.14159265358979323846;

float Density(float x) { return 2.f + 1.5f * std::sin(6.f * float(kPi) * x); }

struct PassResult {
  double mean, variance;  // of the pass mean, of one estimate
  uint64_t clamps;
};

// One pass of n ratio-tracking estimates along the x axis of the unit box.
PassResult RatioTrackingPass(pnt::ProgressiveMajorants &pm, std::mt19937_64 &rng,
                             int n) {
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  const float o[3] = {-0.5f, 0.5f, 0.5f}, d[3] = {1.f, 0.f, 0.f};
  const Spectrum4 sigma_t = Spec(1.f, 1.f, 1.f, 1.f);  // per unit density
  const float albedo = 0.8f;
  double sum = 0, sum2 = 0;
  pnt_recorder *rec = pm.LocalRecorder();
  for (int i = 0; i < n; ++i) {
    double T = 1;
    pnt::SegmentIterator<Spectrum4, 4> it(pm.grid().get(), o, d, 0.f, 10.f,
                                          sigma_t);
    while (auto s = it.Next()) {
      float t = s->tMin;
      while (true) {
        t -= std::log(1.f - uniform(rng)) / s->sigma_maj[0];
        if (t >= s->tMax) break;
        const float mu = Density(o[0] + t);
        Spectrum4 sa = Spec(mu, mu, mu, mu), ss = sa;
        for (int k = 0; k < 4; ++k) sa[k] *= 1 - albedo, ss[k] *= albedo;
        pnt::ClampScattering<4>(rec, s->cell, s->majorant, s->sigma_maj, sa, ss);
        T *= 1.0 - double(sa[0] + ss[0]) / double(s->sigma_maj[0]);
      }
    }
    sum += T;
    sum2 += T * T;
  }
  pnt::PassRecord record;
  EXPECT_EQ(pm.EndPass(&record), PNT_OK);
  const double mean = sum / n;
  // variance of ONE estimate (unbiased sample variance)
  return {mean, (sum2 / n - mean * mean) * n / (n - 1), record.stats.clamps};
}

}  // namespace

TEST(PbrtConvergence, RatioTrackingFromLowStartConvergesToTransmittance) {
  pnt::Settings settings;
  settings.progressive = true;
  settings.resolution[0] = settings.resolution[1] = settings.resolution[2] = 8;
  const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  std::string error;
  auto pm = pnt::ProgressiveMajorants::Create("test", lo, hi, settings, &error);
  ASSERT_TRUE(pm) << error;
  const double T = std::exp(-2.0);
  std::mt19937_64 rng(20230806);
  const int n = 4000;

  PassResult first = RatioTrackingPass(*pm, rng, n);
  EXPECT_GT(first.clamps, 0u);
  EXPECT_GT(first.mean - T, 20 * std::sqrt(first.variance / n));  // biased

  int passes = 1;
  PassResult r = first;
  while (r.clamps > 0 && passes < 30) r = RatioTrackingPass(*pm, rng, n), ++passes;
  ASSERT_EQ(r.clamps, 0u) << "majorants never bounded the density";
  EXPECT_LT(passes, 10);

  const int unbiased_passes = 25;
  double sum = 0, var = 0;
  for (int p = 0; p < unbiased_passes; ++p) {
    PassResult q = RatioTrackingPass(*pm, rng, n);
    EXPECT_EQ(q.clamps, 0u);
    sum += q.mean;
    var += q.variance / n;
  }
  const double mean = sum / unbiased_passes;
  const double se = std::sqrt(var) / unbiased_passes;
  EXPECT_LT(std::abs(mean - T), 4 * se) << "mean " << mean << " T " << T;
  // Every cell on the ray now bounds the density by at least the delta.
  for (uint32_t x = 0; x < 8; ++x) {
    float maxd = 0;
    for (int k = 0; k <= 1000; ++k)
      maxd = std::max(maxd, Density((float(x) + float(k) / 1000.f) / 8.f));
    const uint32_t cell = x + 8 * (4 + 8 * 4);
    EXPECT_GE(pm->grid().majorant(cell), maxd - 1e-3f) << x;
  }
}
