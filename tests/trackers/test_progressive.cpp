// SPDX-License-Identifier: Apache-2.0
// Statistical tests of the variance law of ratio tracking under a
// non-bounding majorant, of progressive null tracking from 0.01 (discovery
// in finitely many passes, consistent running average), and of adaptive
// ratio tracking's cost x variance.
#include "tracker_test_util.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace {

// int mu^2 / mu_bar along the ray, segment by segment (composite
// Gauss-Legendre on the float density; test-side).
double int_mu2_over_majorant(const pnt_medium &m, const pnt_grid *g, const TestRay &r) {
  pnt_segment_iterator it;
  pnt_segment_iterator_init(&it, g, r.o, r.d, r.t0, r.t1);
  pnt_segment s;
  static const double x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
  static const double w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  double sum = 0.0;
  while (pnt_segment_iterator_next(&it, &s)) {
    const int pieces = 200;
    const double h = (double(s.t1) - s.t0) / pieces;
    for (int i = 0; i < pieces; ++i)
      for (int j = 0; j < 3; ++j) {
        const double t = s.t0 + (i + 0.5) * h + 0.5 * h * x[j];
        const float p[3] = {float(r.o[0] + t * r.d[0]), float(r.o[1] + t * r.d[1]),
                            float(r.o[2] + t * r.d[2])};
        const double mu = pnt_medium_density(&m, p);
        sum += 0.5 * h * w[j] * mu * mu / s.majorant;
      }
  }
  return sum;
}

struct VarianceCase {
  int medium;
  float majorant;  // constant majorant (0: half the per-cell maxima, 16^3)
  float o[3], d[3];
};

class RatioVarianceLaw : public ::testing::TestWithParam<VarianceCase> {};

TEST_P(RatioVarianceLaw, RelativeVarianceIsExpIntMu2OverMajorantMinusOne) {
  const VarianceCase c = GetParam();
  Medium med(c.medium);
  Grid g = c.majorant > 0 ? unit_grid(1, c.majorant) : per_cell_max_grid(med.m, 16);
  if (c.majorant == 0) scale_grid(g.get(), 0.5f);
  TestRay ray;
  for (int k = 0; k < 3; ++k) {
    ray.o[k] = c.o[k];
    ray.d[k] = c.d[k];
  }
  pnt_medium_optical_depth(&med.m, ray.o, ray.d, ray.t0, ray.t1, &ray.tau, nullptr);
  const double T = ray.T();
  const double predicted = std::exp(int_mu2_over_majorant(med.m, g.get(), ray)) - 1.0;
  pnt_tracker tr = make_tracker(g.get(), &med.m);
  Stats sq;  // (X - T)^2 / T^2
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    pnt_rng rng;
    pnt_rng_init(&rng, 99, uint32_t(i), 2, 0);
    float x;
    pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, ray.o, ray.d, ray.t0, ray.t1, &rng, &x);
    sq.add((x - T) * (x - T) / (T * T));
  }
  std::printf("relative variance: measured %.4f +- %.4f, predicted %.4f\n", sq.mean,
              sq.stderr_(), predicted);
  ASSERT_LT(sq.stderr_(), 0.1 * predicted) << "not measurable with this many samples";
  EXPECT_LT(std::fabs(sq.mean - predicted), 4.0 * sq.stderr_());
  EXPECT_GT(tr.counts.exceeded, 0u) << "the case must be non-bounding";
}

INSTANTIATE_TEST_SUITE_P(
    NonBounding, RatioVarianceLaw,
    ::testing::Values(VarianceCase{0, 1.2f, {0.2f, 0.5f, 0.5f}, {0.6f, 0.0f, 0.0f}},
                      VarianceCase{1, 1.5f, {0.1f, 0.5f, 0.5f}, {0.6f, 0.0f, 0.0f}},
                      VarianceCase{3, 1.8f, {0.1f, 0.2f, 0.3f}, {0.5f, 0.5f, 0.2f}},
                      VarianceCase{2, 0.0f, {0.1f, 0.4f, 0.5f}, {0.8f, 0.1f, 0.0f}},
                      VarianceCase{4, 0.0f, {0.2f, 0.3f, 0.4f}, {0.6f, 0.4f, 0.2f}}));

// Progressive null tracking from 0.01 on every medium.
class Progressive : public ::testing::TestWithParam<int> {};

TEST_P(Progressive, DiscoversABoundingGridAndTheRunningAverageConverges) {
  Medium med(GetParam());
  // 4^3 cells from 0.01, delta 0.2 (the paper's values). A pass is 8192
  // discovery rays (like one sample per pixel of a 90^2 image) plus the
  // samples of the 8 evaluation rays.
  Grid g = unit_grid(4, 0.01f, 0.2f);
  Recorder rec = recorder_of(g.get());
  pnt_tracker tr = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, rec.get());
  const int passes = 64, discovery_rays = 8192, samples = 48;
  const int max_passes = 512, quiet_passes = 16;
  auto eval_rays = make_rays(med.m, 8, 700 + GetParam());
  std::vector<Stats> avg(eval_rays.size());  // running average per eval ray
  double bias_sum = 0.0;                     // sum over passes of E[pass] - T
  std::vector<double> bias_at;               // exact bias of the average at 2^k
  std::vector<uint64_t> clamps;
  int quiet = 0, p = 0;
  for (; p < passes || (p < max_passes && quiet < quiet_passes); ++p) {
    if (p < passes) {
      // the expected value of this pass: the clamped medium's transmittance
      auto Tc = clamped_transmittances(med.m, g.get(), eval_rays);
      for (size_t k = 0; k < eval_rays.size(); ++k) {
        bias_sum += (Tc[k] - eval_rays[k].T()) / double(eval_rays.size());
        Stats pass_mean;
        for (int s = 0; s < samples; ++s) {
          pnt_rng rng;
          pnt_rng_init(&rng, 5, uint32_t(k * samples + s), uint32_t(p), 1);
          float x;
          pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, eval_rays[k].o, eval_rays[k].d,
                                     0, 1, &rng, &x);
          pass_mean.add(x);
        }
        avg[k].add(pass_mean.mean);
      }
    }
    InputRng ray_rng(uint64_t(p) * 7919 + GetParam());
    for (int i = 0; i < discovery_rays; ++i) {
      float o[3], d[3];
      random_chord(ray_rng, o, d);
      pnt_rng rng;
      pnt_rng_init(&rng, 6, uint32_t(i), uint32_t(p), 2);
      float x;
      pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, o, d, 0, 1, &rng, &x);
    }
    pnt_pass_stats st;
    ASSERT_EQ(pnt_grid_end_pass(g.get(), &tr.recorder, 1, &st), PNT_OK);
    clamps.push_back(st.clamps);
    quiet = st.clamps == 0 ? quiet + 1 : 0;
    if (p < passes && ((p + 1) & p) == 0) bias_at.push_back(bias_sum / (p + 1));
  }
  std::printf("%s: clamps in pass 0/1/2/4/8/16/32: %llu %llu %llu %llu %llu %llu %llu; "
              "last clamping pass %d\n",
              pnt_medium_kind_name(med.m.kind), (unsigned long long)clamps[0],
              (unsigned long long)clamps[1], (unsigned long long)clamps[2],
              (unsigned long long)clamps[4], (unsigned long long)clamps[8],
              (unsigned long long)clamps[16], (unsigned long long)clamps[32],
              p - quiet - 1);
  ASSERT_GE(bias_at.size(), 7u);
  EXPECT_GT(clamps[0], 0u);
  EXPECT_GE(quiet, quiet_passes) << "clamps must stop within finitely many passes";
  // bias of the running average at 1, 2, 4, ..., 64 passes: shrinks
  for (size_t k = 0; k < bias_at.size(); ++k) std::printf("  bias(%d) = %.3e\n", 1 << k, bias_at[k]);
  for (size_t k = 1; k < bias_at.size(); ++k) EXPECT_LT(bias_at[k], bias_at[k - 1]);
  // O(1/N) once discovered: passes 32..63 add < 10% of the bias of 0..31
  EXPECT_LT(bias_at[6], 0.55 * bias_at[5]);
  // the measured running average is T + that bias, within its noise
  double err = 0.0, var = 0.0;
  for (size_t k = 0; k < eval_rays.size(); ++k) {
    err += (avg[k].mean - eval_rays[k].T()) / double(eval_rays.size());
    var += avg[k].variance() / avg[k].n / double(eval_rays.size() * eval_rays.size());
  }
  EXPECT_LT(std::fabs(err - bias_at.back()), 4.0 * std::sqrt(var) + 1e-9);
}

std::string medium_name(const ::testing::TestParamInfo<int> &info) {
  Medium m(info.param);
  return pnt_medium_kind_name(m.m.kind);
}

INSTANTIATE_TEST_SUITE_P(Standard, Progressive, ::testing::Range(0, PNT_MEDIUM_STANDARD_COUNT),
                         medium_name);

// Discovery probes in the regime where discovery is slow: few rays per pass
// (512 "pixels", one ratio-tracking sample each) on an 8^3 grid from 0.01.
// Every pass must stay an exact estimator of its clamped medium (the
// estimates minus the clamped transmittances average to 0 within 4 standard
// errors), and with probes the passes after the first one add almost no
// bias: N x bias(N) stays within 10% of bias(1) (all of which is the first
// pass, run at 0.01 everywhere), while without probes it keeps growing.
class ProgressiveProbes : public ::testing::TestWithParam<int> {};

TEST_P(ProgressiveProbes, KeepEveryPassExactAndRemoveTheBiasOfLaterPasses) {
  Medium med(GetParam());
  const int n_rays = 512, passes = 64, bias_rays = 24;
  auto rays = make_rays(med.m, n_rays, 900 + GetParam());
  double growth[2] = {0, 0};  // N bias(N) / bias(1) at N = passes
  for (int probes = 0; probes < 2; ++probes) {
    Grid g = unit_grid(8, 0.01f, 0.2f);
    Recorder rec = recorder_of(g.get());
    pnt_tracker tr = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, rec.get());
    tr.probe_rate = probes ? 1.0f : 0.0f;
    Stats diff;              // x - Tc over the bias rays and passes
    double bias_sum = 0.0;   // sum over passes of mean relative (Tc - T)/T
    double bias_first = 0.0;
    std::vector<double> Tc(bias_rays);
    std::vector<std::vector<float>> seen(bias_rays);  // majorants along ray at last Tc
    for (int p = 0; p < passes; ++p) {
      for (int i = 0; i < bias_rays; ++i) {  // Tc only when the ray's majorants changed
        std::vector<float> now;
        pnt_segment_iterator it;
        pnt_segment s;
        pnt_segment_iterator_init(&it, g.get(), rays[i].o, rays[i].d, 0, 1);
        while (pnt_segment_iterator_next(&it, &s)) now.push_back(s.majorant);
        if (p == 0 || now != seen[i]) {
          double tau = 0.0;
          pnt_medium_grid_clamped_depth(&med.m, g.get(), rays[i].o, rays[i].d, 0, 1, &tau,
                                        nullptr);
          Tc[i] = std::exp(-tau);
          seen[i] = now;
        }
        bias_sum += (Tc[i] - rays[i].T()) / rays[i].T() / bias_rays;
      }
      if (p == 0) bias_first = bias_sum;
      for (int i = 0; i < n_rays; ++i) {
        pnt_rng rng;
        pnt_rng_init(&rng, 12, uint32_t(i), uint32_t(p), 0);
        float x;
        ASSERT_EQ(pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, rays[i].o, rays[i].d, 0,
                                             1, &rng, &x),
                  PNT_OK);
        if (i < bias_rays) diff.add(x - Tc[i]);
      }
      pnt_recorder *r = rec.get();
      ASSERT_EQ(pnt_grid_end_pass(g.get(), &r, 1, nullptr), PNT_OK);
    }
    growth[probes] = bias_sum / bias_first;
    std::printf("%s, probes %s: bias(1) %.3e, %d x bias(%d) %.3e; mean(x - Tc) %.2e +- %.1e; "
                "probes %.2f%% of %llu evaluations\n",
                pnt_medium_kind_name(med.m.kind), probes ? "on" : "off", bias_first, passes,
                passes, bias_sum, diff.mean, diff.stderr_(),
                100.0 * double(tr.counts.probes) / double(tr.counts.evaluations),
                (unsigned long long)tr.counts.evaluations);
    EXPECT_LT(std::fabs(diff.mean), 4.0 * diff.stderr_()) << "a pass is not exact";
    ASSERT_GT(bias_first, 0.0);
  }
  EXPECT_LT(growth[1], 1.10) << "with probes, passes 2.." << passes << " add bias";
  EXPECT_GT(growth[0], 3.0) << "without probes discovery should be slow here";
}

INSTANTIATE_TEST_SUITE_P(Standard, ProgressiveProbes,
                         ::testing::Range(0, PNT_MEDIUM_STANDARD_COUNT), medium_name);

// Adaptive ratio tracking: unbiased (test_unbiased.cpp) and, on smooth
// media, cheaper: evaluations per estimate x variance below ratio
// tracking's, by more than the sampling error of both.
class AdaptiveCost : public ::testing::TestWithParam<int> {};

TEST_P(AdaptiveCost, AdaptiveRatioBeatsRatioTrackingOnCostTimesVariance) {
  Medium med(GetParam());
  Grid g = bounding_grid(med.m, 16);
  auto rays = make_rays(med.m, 48, 800 + GetParam());
  auto T = transmittances(rays);
  double product[2], se[2];
  const pnt_transmittance_estimator est[2] = {PNT_ESTIMATOR_RATIO, PNT_ESTIMATOR_ADAPTIVE_RATIO};
  for (int e = 0; e < 2; ++e) {
    pnt_tracker tr = make_tracker(g.get(), &med.m);
    const int n = 40000;
    Stats sq;
    for (int i = 0; i < n; ++i) {
      const size_t k = size_t(i) % rays.size();
      pnt_rng rng;
      pnt_rng_init(&rng, 3, uint32_t(i), 3, 0);
      float x;
      pnt_estimate_transmittance(&tr, est[e], rays[k].o, rays[k].d, 0, 1, &rng, &x);
      sq.add((x - T[k]) * (x - T[k]));
    }
    const double cost = double(tr.counts.evaluations) / n;
    product[e] = cost * sq.mean;
    se[e] = cost * sq.stderr_();
    std::printf("%s %s: evaluations %.2f, variance %.3e, product %.3e +- %.1e\n",
                pnt_medium_kind_name(med.m.kind), pnt_estimator_name(est[e]), cost, sq.mean,
                product[e], se[e]);
  }
  EXPECT_LT(product[1] + 4.0 * se[1], product[0] - 4.0 * se[0]);
}

INSTANTIATE_TEST_SUITE_P(Smooth, AdaptiveCost, ::testing::Values(0, 1, 2, 3), medium_name);

}  // namespace
