// SPDX-License-Identifier: Apache-2.0
// Discovery probes of ProgressiveIterator (medium.hpp, "majorantproberate"):
// only segments still at the initial majorant, recorded but never counted as
// estimator evaluations or used in the estimate, counted as probes, and
// deterministic in (ray, segment, pass) with the requested probability.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using pnt_test::Bounds;
using pnt_test::Params;
using pnt_test::Spec;
using pnt_test::Spectrum4;
using pnt_test::StockHomogeneousIterator;
using pnt_test::XYZ;

namespace {

using It = pnt::pbrt::ProgressiveIterator<StockHomogeneousIterator, 4>;

struct Props {  // like pbrt's MediumProperties (what Probe reads)
  Spectrum4 sigma_a, sigma_s;
};

// A medium of density `density` everywhere on a res^3 grid of [0,1]^3.
struct Fixture {
  pnt::Registry registry;
  pnt::pbrt::MediumMajorants mm;
  Fixture(float rate, float decay, int res) {
    Params params;
    params.bools["progressive"] = true;
    params.ints["majorantres"] = {res};
    params.floats["initialmajorant"] = 0.01f;
    params.floats["majorantproberate"] = rate;
    params.floats["majorantprobedecay"] = decay;
    EXPECT_EQ(mm.Attach(params, "probe", Bounds{{0, 0, 0}, {1, 1, 1}}, 16,
                        registry),
              "");
  }
  // Walks one ray along +x at (y, z), probing every segment with a medium of
  // density `density`; returns the parameters t of the probes.
  std::vector<float> Walk(float y, float z, float density) {
    const Spectrum4 sigma_t = Spec(1.f, 1.f, 2.f, 2.f);
    It it(StockHomogeneousIterator(0.f, 1.f, sigma_t), mm, XYZ{0, y, z},
          XYZ{1, 0, 0}, 0.f, 1.f, sigma_t);
    std::vector<float> ts;
    while (auto s = it.Next()) {
      const auto before = *s;
      pnt::pbrt::Probe(it, *s, [&](float t) {
        EXPECT_GE(t, s->tMin);
        EXPECT_LT(t, s->tMax);
        ts.push_back(t);
        Props p;
        for (int i = 0; i < 4; ++i)
          p.sigma_a[i] = p.sigma_s[i] = 0.5f * density * sigma_t[i];
        return p;
      });
      // The segment the estimator samples with is untouched.
      EXPECT_EQ(s->tMin, before.tMin);
      EXPECT_EQ(s->tMax, before.tMax);
      for (int i = 0; i < 4; ++i) EXPECT_EQ(s->sigma_maj[i], before.sigma_maj[i]);
    }
    return ts;
  }
};

}  // namespace

TEST(PbrtProbes, SettingsDefaultOffAndRejectBadValues) {
  pnt::Settings s;
  Params params;
  ASSERT_EQ(pnt::ReadSettings(params, 16, &s), "");
  EXPECT_EQ(s.probe_rate, 0.f);
  EXPECT_EQ(s.probe_decay, 1.f);
  params.floats["majorantproberate"] = -1.f;
  EXPECT_NE(pnt::ReadSettings(params, 16, &s), "");
  params.floats["majorantproberate"] = 0.5f;
  params.floats["majorantprobedecay"] = NAN;
  EXPECT_NE(pnt::ReadSettings(params, 16, &s), "");
}

TEST(PbrtProbes, RateZeroNeverEvaluates) {
  Fixture f(0.f, 1.f, 4);
  for (int k = 0; k < 16; ++k) EXPECT_TRUE(f.Walk(0.1f + 0.05f * float(k), 0.3f, 2.f).empty());
  ASSERT_EQ(f.registry.EndPassAll(), PNT_OK);
  EXPECT_EQ(f.mm.get()->history()[0].probes, 0u);
  EXPECT_NEAR(f.mm.get()->grid().summary().mean_majorant, 0.01, 1e-7);
}

TEST(PbrtProbes, OnlyAtTheInitialMajorantRecordedNotCountedAsEvaluations) {
  Fixture f(1.f, 1.f, 4);  // p = 1 in pass 0, 1/2 in pass 1
  pnt::ProgressiveMajorants *pm = f.mm.get();
  EXPECT_EQ(pm->probe_probability(), 1.f);
  // One ray through cells 0..3 (y, z in the first cell row): 4 probes.
  EXPECT_EQ(f.Walk(0.1f, 0.1f, 2.f).size(), 4u);
  EXPECT_EQ(pm->probes(), 4u);
  ASSERT_EQ(f.registry.EndPassAll(), PNT_OK);
  const pnt::PassRecord &r = pm->history()[0];
  EXPECT_EQ(r.probes, 4u);
  EXPECT_EQ(r.stats.evaluations, 0u);  // estimator statistics unchanged
  EXPECT_EQ(r.stats.clamps, 0u);
  EXPECT_EQ(r.stats.cells_raised, 4u);  // but the probed cells were raised
  for (uint32_t c = 0; c < 4; ++c)
    EXPECT_NEAR(pm->grid().majorant(c), 2.2f, 1e-5f);
  EXPECT_EQ(pm->grid().majorant(4), 0.01f);
  EXPECT_EQ(pm->probe_probability(), 0.5f);  // 1 / (1 + 1)^1
  // The raised row is never probed again; the next row still may be.
  for (int k = 0; k < 64; ++k) EXPECT_TRUE(f.Walk(0.1f, 0.01f + 0.003f * float(k), 2.f).empty());
  EXPECT_EQ(pm->probes(), 0u);
  // A density below the majorant is recorded as nothing (no raise).
  size_t probed = 0;
  for (int k = 0; k < 64; ++k) probed += f.Walk(0.3f, 0.01f + 0.003f * float(k), 0.005f).size();
  EXPECT_GT(probed, 0u);
  EXPECT_EQ(pm->probes(), probed);
  ASSERT_EQ(f.registry.EndPassAll(), PNT_OK);
  EXPECT_EQ(pm->history()[1].stats.cells_raised, 0u);
  EXPECT_EQ(pm->history()[1].probes, probed);
}

TEST(PbrtProbes, DecisionIsDeterministicAndHasTheRequestedProbability) {
  Fixture f(0.25f, 1.f, 1);  // one cell, one segment per ray, never raised
  pnt::ProgressiveMajorants *pm = f.mm.get();
  const int n = 20000;
  std::vector<float> first(n, -1.f);
  double hits = 0, sum_u = 0;
  for (int k = 0; k < n; ++k) {
    const float y = (float(k) + 0.5f) / float(n);
    auto ts = f.Walk(y, 0.5f, 0.f);
    ASSERT_LE(ts.size(), 1u);
    if (!ts.empty()) {
      first[size_t(k)] = ts[0];
      hits += 1;
      sum_u += double(ts[0]);
    }
    auto again = f.Walk(y, 0.5f, 0.f);  // the same ray in the same pass
    ASSERT_EQ(again.size(), ts.size());
    if (!ts.empty()) {
      EXPECT_EQ(again[0], ts[0]);
    }
  }
  const double p = 0.25, se = std::sqrt(p * (1 - p) / n);
  EXPECT_NEAR(hits / n, p, 4 * se);
  EXPECT_NEAR(sum_u / hits, 0.5, 4 * std::sqrt(1.0 / 12 / hits));  // uniform
  // Next pass: p = 0.25 / 2, and the same rays decide afresh.
  ASSERT_EQ(f.registry.EndPassAll(), PNT_OK);
  EXPECT_FLOAT_EQ(pm->probe_probability(), 0.125f);
  double hits2 = 0, same = 0;
  for (int k = 0; k < n; ++k) {
    auto ts = f.Walk((float(k) + 0.5f) / float(n), 0.5f, 0.f);
    hits2 += double(ts.size());
    if (!ts.empty() && ts[0] == first[size_t(k)]) same += 1;
  }
  const double p2 = 0.125, se2 = std::sqrt(p2 * (1 - p2) / n);
  EXPECT_NEAR(hits2 / n, p2, 4 * se2);
  EXPECT_LT(same, 10);  // the pass enters the hash
}

TEST(PbrtProbes, DecayFollowsTheRule) {
  Fixture f(3.f, 2.f, 2);
  pnt::ProgressiveMajorants *pm = f.mm.get();
  for (int pass = 0; pass < 6; ++pass) {
    EXPECT_FLOAT_EQ(pm->probe_probability(),
                    std::min(1.f, 3.f / float((1 + pass) * (1 + pass))));
    ASSERT_EQ(f.registry.EndPassAll(), PNT_OK);
  }
}
