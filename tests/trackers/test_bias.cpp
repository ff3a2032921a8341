// SPDX-License-Identifier: Apache-2.0
// Right at every pass count: on the hard media (thin dense shell, narrow
// tall peaks on cell corners/edges/faces, an empty medium with a small dense
// core) the image average of every estimator, with the renderer defaults
// (discovery before the first image pass, the warm-up rule of
// pnt_schedule.h, discovery probes 0.1), is within 3 standard errors of the
// exact transmittance at 64, 256 and 1024 passes; the paper's method alone
// (no discovery, no warm-up, no probes) fails the same test (negative
// control). Every pass is a "frame" of the same test rays, as a renderer's
// pass is one sample per pixel; discovery traces those rays with
// pnt_tracker_discover.
#include "tracker_test_util.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

struct HardMedium {
  pnt_medium m{};
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_HARD_VOXEL_COUNT);
  explicit HardMedium(uint32_t index) { pnt_medium_hard(index, &m, voxels.data()); }
};

// Estimator e: the four transmittance estimators, then the escape weight of
// the two free-flight samplers (E = T as well).
const int kEstimators = PNT_ESTIMATOR_COUNT + 2;
const int kRays = 512;  // the "pixels" of a pass
std::string estimator_label(int e) {
  if (e < PNT_ESTIMATOR_COUNT) return pnt_estimator_name(pnt_transmittance_estimator(e));
  return std::string("ff-") + pnt_free_flight_name(pnt_free_flight_method(e - PNT_ESTIMATOR_COUNT));
}

// Residual ratio tracking's control: 0.1 x the majorant. Its default (half
// the majorant) is a poor control in a cell that is mostly empty but has a
// huge majorant (a peak cell: m = 400): every tentative point in empty space
// multiplies the weight by 1 + c/r = 2, so the relative variance is about
// exp(c^2 L / r) = exp(12) per crossing; the sample standard error of such
// a heavy-tailed estimate is meaningless. With c = 0.1 m it is exp(0.28).
float tenth_majorant(void *, const pnt_segment *s) { return 0.1f * s->majorant; }

float estimate(pnt_tracker &tr, int e, const TestRay &r, pnt_rng *rng) {
  if (e < PNT_ESTIMATOR_COUNT) {
    float x = 0;
    pnt_estimate_transmittance(&tr, pnt_transmittance_estimator(e), r.o, r.d, r.t0, r.t1, rng, &x);
    return x;
  }
  pnt_collision c;
  pnt_sample_free_flight(&tr, pnt_free_flight_method(e - PNT_ESTIMATOR_COUNT), r.o, r.d, r.t0,
                         r.t1, rng, &c);
  return c.collided ? 0.0f : c.weight;
}

struct Check {
  uint64_t passes;
  double mean, se;  // of estimate - T over the image's estimates
};

struct BiasRun {
  std::vector<Check> checks;
  uint64_t warmup = 0, rounds = 0;
  double discovery_evals = 0, evals_per_pass = 0;
  std::vector<double> fraction;  // indicator per record (rounds, then passes)
};

// One render: image_passes passes in the image (checked at each of
// `checkpoints`), with or without the defaults.
BiasRun render(const HardMedium &h, const std::vector<TestRay> &rays, int e, bool defaults,
               const std::vector<uint64_t> &checkpoints) {
  const uint32_t res = 16;
  Grid g = unit_grid(res, 0.01f, 0.2f);
  Recorder rec = recorder_of(g.get());
  pnt_tracker tr = make_tracker(g.get(), &h.m, PNT_MAJORANT_PROGRESSIVE, rec.get());
  tr.probe_rate = defaults ? 0.1f : 0.0f;
  tr.control = tenth_majorant;
  pnt_schedule_desc sd;
  pnt_schedule_desc_init(&sd);
  sd.discovery_budget = 16.0 * res * res * res;  // pnt-render's rule: 16 per cell
  if (!defaults) {
    sd.discovery_rounds = 0;
    sd.warmup = 0;
  }
  pnt_schedule *s = nullptr;
  EXPECT_EQ(pnt_schedule_create(&sd, checkpoints.front(), &s), PNT_OK);
  const std::unique_ptr<pnt_schedule, void (*)(pnt_schedule *)> owner(s, pnt_schedule_destroy);
  BiasRun out;
  pnt_recorder *r = rec.get();
  while (pnt_schedule_discovering(s)) {
    for (size_t i = 0; i < rays.size(); ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, 31, uint32_t(i), pnt_schedule_rounds(s), 9);
      pnt_tracker_discover(&tr, rays[i].o, rays[i].d, rays[i].t0, rays[i].t1,
                           pnt_schedule_discovery_points(s), &rng, nullptr);
    }
    pnt_pass_stats st;
    EXPECT_EQ(pnt_grid_end_pass(g.get(), &r, 1, &st), PNT_OK);
    pnt_schedule_end_round(s, &st);
    out.discovery_evals += double(st.evaluations);
    out.fraction.push_back(st.initial_path_fraction);
  }
  Stats d;
  uint64_t pass = 0, image_evals = 0;
  for (size_t c = 0; c < checkpoints.size(); ++pass) {
    const bool enters = pnt_schedule_pass_weight(s, 1.0) > 0.0;
    for (size_t i = 0; i < rays.size(); ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, 17, uint32_t(i), uint32_t(pass), uint32_t(e));
      const float x = estimate(tr, e, rays[i], &rng);
      if (enters) d.add(double(x) - rays[i].T());
    }
    pnt_pass_stats st;
    EXPECT_EQ(pnt_grid_end_pass(g.get(), &r, 1, &st), PNT_OK);
    image_evals += st.evaluations;
    pnt_schedule_end_pass(s, &st, 1.0);
    if (out.fraction.size() < 64) out.fraction.push_back(st.initial_path_fraction);
    if (pnt_schedule_entered_passes(s) == checkpoints[c]) {
      out.checks.push_back({checkpoints[c], d.mean, d.stderr_()});
      ++c;
    }
  }
  out.warmup = pnt_schedule_warmup_passes(s);
  out.rounds = pnt_schedule_rounds(s);
  out.evals_per_pass = double(image_evals) / double(pass);
  return out;
}

struct Case {
  uint32_t medium;
  int estimator;
};

class HardMediaBias : public ::testing::TestWithParam<Case> {};

TEST_P(HardMediaBias, DefaultsAreWithin3SEAt64_256_1024PassesThePapersMethodIsNot) {
  const Case c = GetParam();
  HardMedium h(c.medium);
  auto rays = hard_rays(h.m, c.medium, kRays, 4000 + c.medium);
  const BiasRun def = render(h, rays, c.estimator, true, {64, 256, 1024});
  // PNT_BIAS_TABLE=1 (outside CI): the paper's method at all pass counts too
  const bool table = std::getenv("PNT_BIAS_TABLE") != nullptr;
  const BiasRun paper = render(h, rays, c.estimator, false,
                               table ? std::vector<uint64_t>{64, 256, 1024} : std::vector<uint64_t>{64});
  std::printf("%s %s: discovery %llu rounds, %.0f evaluations (%.2f passes' worth), warm-up "
              "%llu passes\n",
              pnt_medium_hard_name(c.medium), estimator_label(c.estimator).c_str(),
              (unsigned long long)def.rounds, def.discovery_evals,
              def.discovery_evals / def.evals_per_pass, (unsigned long long)def.warmup);
  std::printf("  indicator (rounds, then passes):");
  for (size_t k = 0; k < def.fraction.size() && k < 12; ++k) std::printf(" %.3f", def.fraction[k]);
  std::printf("\n");
  for (const Check &k : def.checks)
    std::printf("  defaults, %4llu passes: bias %+.2e +- %.1e (%+.1f SE)\n",
                (unsigned long long)k.passes, k.mean, k.se, k.mean / k.se);
  for (const Check &k : paper.checks)
    std::printf("  paper's method, %4llu passes: bias %+.2e +- %.1e (%+.1f SE)\n",
                (unsigned long long)k.passes, k.mean, k.se, k.mean / k.se);
  const Check &p = paper.checks[0];
  for (const Check &k : def.checks)
    EXPECT_LT(std::fabs(k.mean), 3.0 * k.se) << "defaults biased at " << k.passes << " passes";
  EXPECT_GT(std::fabs(p.mean), 3.0 * p.se) << "negative control: the paper's method passes";
}

std::vector<Case> all_cases() {
  std::vector<Case> v;
  for (uint32_t m = 0; m < PNT_MEDIUM_HARD_COUNT; ++m)
    for (int e = 0; e < kEstimators; ++e) v.push_back({m, e});
  return v;
}

std::string case_name(const ::testing::TestParamInfo<Case> &info) {
  std::string s = std::string(pnt_medium_hard_name(info.param.medium)) + "_" +
                  estimator_label(info.param.estimator);
  for (char &ch : s)
    if (ch == '-') ch = '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(Hard, HardMediaBias, ::testing::ValuesIn(all_cases()), case_name);

}  // namespace
