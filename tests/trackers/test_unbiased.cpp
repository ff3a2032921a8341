// SPDX-License-Identifier: Apache-2.0
// Statistical tests: every estimator is unbiased with a bounding majorant
// (|mean - T| < 4 standard errors, over many rays and every standard
// medium), the clamped modes estimate exactly the clamped medium, and the
// test can fail: known-biased set-ups are detected as biased.
#include "tracker_test_util.h"

#include <gtest/gtest.h>

namespace {

constexpr int kRays = 48;
constexpr int kSamples = 24000;

const pnt_transmittance_estimator kEstimators[] = {
    PNT_ESTIMATOR_RATIO, PNT_ESTIMATOR_TRACK_LENGTH, PNT_ESTIMATOR_RESIDUAL_RATIO,
    PNT_ESTIMATOR_ADAPTIVE_RATIO};

class PerMedium : public ::testing::TestWithParam<int> {};

TEST_P(PerMedium, EveryEstimatorIsUnbiasedWithTheOracleGrid) {
  Medium med(GetParam());
  Grid g = bounding_grid(med.m, 16);
  auto rays = make_rays(med.m, kRays, 11 + GetParam());
  auto T = transmittances(rays);
  for (auto mode : {PNT_MAJORANT_FIXED, PNT_MAJORANT_CLAMPED}) {
    for (auto est : kEstimators) {
      pnt_tracker tr = make_tracker(g.get(), &med.m, mode);
      RunResult r = run_transmittance(tr, est, rays, T, kSamples, 100 + est);
      EXPECT_EQ(r.exceeded, 0u) << "the grid must bound the medium";
      EXPECT_LT(std::fabs(r.d.mean), 4.0 * r.d.stderr_() + 1e-9)
          << pnt_medium_kind_name(med.m.kind) << " " << pnt_estimator_name(est) << " "
          << pnt_majorant_mode_name(mode) << " mean error " << r.d.mean << " se "
          << r.d.stderr_();
    }
  }
}

TEST_P(PerMedium, EveryEstimatorIsUnbiasedWithAConservativeConstantMajorant) {
  Medium med(GetParam());
  const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  float mx;
  pnt_medium_box_max(&med.m, lo, hi, &mx, nullptr);
  Grid g = unit_grid(4, 4.0f * mx);
  auto rays = make_rays(med.m, kRays, 21 + GetParam());
  auto T = transmittances(rays);
  for (auto est : kEstimators) {
    pnt_tracker tr = make_tracker(g.get(), &med.m);
    RunResult r = run_transmittance(tr, est, rays, T, kSamples / 2, 200 + est);
    EXPECT_EQ(r.exceeded, 0u);
    EXPECT_LT(std::fabs(r.d.mean), 4.0 * r.d.stderr_() + 1e-9)
        << pnt_medium_kind_name(med.m.kind) << " " << pnt_estimator_name(est);
  }
}

// CLAMPED and PROGRESSIVE (inside one pass) with a non-bounding grid (half
// the oracle) estimate exp(-int min(mu, majorant)), not T.
TEST_P(PerMedium, ClampedModesEstimateTheClampedMedium) {
  Medium med(GetParam());
  Grid g = per_cell_max_grid(med.m, 16);
  scale_grid(g.get(), 0.5f);
  auto rays = make_rays(med.m, kRays, 31 + GetParam());
  auto Tc = clamped_transmittances(med.m, g.get(), rays);
  auto T = transmittances(rays);
  Recorder rec = recorder_of(g.get());
  for (auto mode : {PNT_MAJORANT_CLAMPED, PNT_MAJORANT_PROGRESSIVE}) {
    for (auto est : kEstimators) {
      pnt_tracker tr = make_tracker(g.get(), &med.m, mode, rec.get());
      RunResult r = run_transmittance(tr, est, rays, Tc, kSamples, 300 + est);
      EXPECT_GT(r.exceeded, 0u) << "half the oracle must be exceeded somewhere";
      EXPECT_LT(std::fabs(r.d.mean), 4.0 * r.d.stderr_() + 1e-9)
          << pnt_medium_kind_name(med.m.kind) << " " << pnt_estimator_name(est) << " "
          << pnt_majorant_mode_name(mode);
      // ...and the clamped medium's answer is detectably not T (power).
      double mean_T = 0.0;
      for (int i = 0; i < kSamples; ++i) mean_T += T[size_t(i) % T.size()] / kSamples;
      EXPECT_GT(r.x.mean - mean_T, 4.0 * r.x.stderr_())
          << pnt_medium_kind_name(med.m.kind) << " " << pnt_estimator_name(est);
    }
  }
  pnt_recorder_counts c;
  pnt_recorder_get_counts(rec.get(), &c);
  EXPECT_GT(c.clamps, 0u);
  EXPECT_GT(pnt_recorder_exceeded_cells(rec.get()), 0u);
}

// Free flights: E[w 1{escaped}] = T and E[w 1{collided, t <= s}] =
// 1 - T(0, s), for a bounding grid (delta, weighted delta) and for a
// non-bounding FIXED grid (weighted delta only: signed weights).
struct FlightCheck {
  Stats escape, cdf;
};

FlightCheck run_flights(pnt_tracker &tr, pnt_free_flight_method method,
                        const std::vector<TestRay> &rays, const std::vector<double> &T,
                        const std::vector<double> &cdf_ref, float s, int n, uint64_t seed) {
  FlightCheck f;
  for (int i = 0; i < n; ++i) {
    const size_t k = size_t(i) % rays.size();
    pnt_rng rng;
    pnt_rng_init(&rng, seed, uint32_t(i), 1, 0);
    pnt_collision c;
    pnt_sample_free_flight(&tr, method, rays[k].o, rays[k].d, rays[k].t0, rays[k].t1, &rng, &c);
    f.escape.add((c.collided ? 0.0 : double(c.weight)) - T[k]);
    f.cdf.add((c.collided && c.t <= s ? double(c.weight) : 0.0) - cdf_ref[k]);
  }
  return f;
}

TEST_P(PerMedium, FreeFlightsAreUnbiased) {
  Medium med(GetParam());
  Grid g = bounding_grid(med.m, 16);
  auto rays = make_rays(med.m, kRays, 41 + GetParam());
  auto T = transmittances(rays);
  const float s = 0.5f;
  std::vector<double> cdf;
  for (const auto &r : rays) {
    double tau;
    pnt_medium_optical_depth(&med.m, r.o, r.d, 0.0, s, &tau, nullptr);
    cdf.push_back(1.0 - std::exp(-tau));
  }
  for (auto method : {PNT_FREE_FLIGHT_DELTA, PNT_FREE_FLIGHT_WEIGHTED_DELTA}) {
    pnt_tracker tr = make_tracker(g.get(), &med.m);
    FlightCheck f = run_flights(tr, method, rays, T, cdf, s, kSamples, 400 + method);
    EXPECT_LT(std::fabs(f.escape.mean), 4.0 * f.escape.stderr_() + 1e-9)
        << pnt_medium_kind_name(med.m.kind) << " " << pnt_free_flight_name(method);
    EXPECT_LT(std::fabs(f.cdf.mean), 4.0 * f.cdf.stderr_() + 1e-9)
        << pnt_medium_kind_name(med.m.kind) << " " << pnt_free_flight_name(method);
  }
  // Non-bounding FIXED grid (0.6 x oracle): weighted delta stays unbiased,
  // delta tracking is biased (it clamps implicitly) and the test sees it.
  Grid low = per_cell_max_grid(med.m, 16);
  scale_grid(low.get(), 0.6f);
  pnt_tracker tr = make_tracker(low.get(), &med.m);
  FlightCheck w = run_flights(tr, PNT_FREE_FLIGHT_WEIGHTED_DELTA, rays, T, cdf, s, kSamples, 501);
  EXPECT_LT(std::fabs(w.escape.mean), 4.0 * w.escape.stderr_() + 1e-9)
      << pnt_medium_kind_name(med.m.kind);
  EXPECT_LT(std::fabs(w.cdf.mean), 4.0 * w.cdf.stderr_() + 1e-9)
      << pnt_medium_kind_name(med.m.kind);
  FlightCheck d = run_flights(tr, PNT_FREE_FLIGHT_DELTA, rays, T, cdf, s, kSamples, 502);
  EXPECT_GT(d.escape.mean, 4.0 * d.escape.stderr_())
      << "delta tracking under a low majorant over-estimates T: "
      << pnt_medium_kind_name(med.m.kind);
}

TEST_P(PerMedium, TrackLengthWithALowFixedMajorantIsDetectablyBiased) {
  // The negative control of the unbiasedness test: it must fail here.
  Medium med(GetParam());
  Grid g = per_cell_max_grid(med.m, 16);
  scale_grid(g.get(), 0.5f);
  auto rays = make_rays(med.m, kRays, 51 + GetParam());
  auto T = transmittances(rays);
  pnt_tracker tr = make_tracker(g.get(), &med.m);
  RunResult r = run_transmittance(tr, PNT_ESTIMATOR_TRACK_LENGTH, rays, T, kSamples, 600);
  EXPECT_GT(r.d.mean, 4.0 * r.d.stderr_()) << pnt_medium_kind_name(med.m.kind);
  // ratio tracking stays unbiased under the same low majorant
  RunResult q = run_transmittance(tr, PNT_ESTIMATOR_RATIO, rays, T, kSamples, 601);
  EXPECT_LT(std::fabs(q.d.mean), 4.0 * q.d.stderr_() + 1e-9) << pnt_medium_kind_name(med.m.kind);
}

std::string medium_name(const ::testing::TestParamInfo<int> &info) {
  Medium m(info.param);
  return pnt_medium_kind_name(m.m.kind);
}

INSTANTIATE_TEST_SUITE_P(Standard, PerMedium, ::testing::Range(0, PNT_MEDIUM_STANDARD_COUNT),
                         medium_name);

}  // namespace
