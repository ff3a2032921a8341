// SPDX-License-Identifier: Apache-2.0
// Discovery probes (pnt_tracker.probe_rate; beyond the paper): they never
// change an estimate or the ray's random stream, they record excess in
// cells still at the initial majorant, they follow the documented
// probability schedule, and they are counted. Light enough for the
// sanitizer builds.
#include "tracker_test_util.h"

#include <gtest/gtest.h>

#include <cstring>
#include <set>

namespace {

float nan_density(void *, const float *) { return NAN; }
// Below the default initial majorant 0.01 everywhere: cells never rise.
float faint_density(void *, const float *) { return 0.005f; }

// Everything one call produced, for bit-exact comparisons.
struct CallResult {
  float estimate = 0.0f;
  pnt_collision collision{};
  uint32_t rng_counter = 0;
};

// Call k of a fixed sequence: estimator k % 4 or a free flight (k % 6 >= 4).
CallResult call(pnt_tracker &t, int k, const TestRay &r, uint32_t stream) {
  CallResult out;
  pnt_rng rng;
  pnt_rng_init(&rng, 21, stream, 0, 0);
  const int what = k % 6;
  if (what < 4) {
    EXPECT_EQ(pnt_estimate_transmittance(&t, pnt_transmittance_estimator(what), r.o, r.d, 0, 1,
                                         &rng, &out.estimate),
              PNT_OK);
  } else {
    EXPECT_EQ(pnt_sample_free_flight(&t, pnt_free_flight_method(what - 4), r.o, r.d, 0, 1, &rng,
                                     &out.collision),
              PNT_OK);
  }
  out.rng_counter = rng.counter;
  return out;
}

TEST(TrackerProbes, DefaultsAndValidation) {
  Medium med(0);
  Grid g = unit_grid(4, 0.01f);
  pnt_tracker t = make_tracker(g.get(), &med.m);
  EXPECT_EQ(t.probe_rate, 0.0f);
  EXPECT_EQ(t.probe_decay, 1.0f);
  for (float bad : {-1.0f, float(NAN), float(INFINITY)}) {
    t.probe_rate = bad;
    EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
    t.probe_rate = 1.0f;
    t.probe_decay = bad;
    EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
    t.probe_decay = 1.0f;
  }
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_OK);
}

// The estimates, collisions and rng states are bit-identical with probes on
// and off, for every estimator and free-flight method, on a grid whose cells
// are partly at the initial majorant and partly raised.
TEST(TrackerProbes, NeverChangeTheEstimateOrTheRayStream) {
  for (int medium : {0, 2, 5}) {
    Medium med(medium);
    Grid g = unit_grid(8, 0.01f);
    // raise every other cell so both kinds of segments occur
    std::vector<float> v(pnt_grid_cell_count(g.get()));
    for (size_t c = 0; c < v.size(); ++c) v[c] = c % 2 ? 0.01f : 3.0f;
    ASSERT_EQ(pnt_grid_set_majorants(g.get(), v.data(), v.size()), PNT_OK);
    Recorder on_rec = recorder_of(g.get()), off_rec = recorder_of(g.get());
    pnt_tracker on = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, on_rec.get());
    pnt_tracker off = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, off_rec.get());
    on.probe_rate = 1.0f;  // pass 0: p = 1, every initial segment is probed
    auto rays = make_rays(med.m, 24, 31 + medium);
    for (int k = 0; k < 240; ++k) {
      const TestRay &r = rays[size_t(k) % rays.size()];
      const CallResult a = call(on, k, r, uint32_t(k)), b = call(off, k, r, uint32_t(k));
      ASSERT_EQ(std::memcmp(&a.estimate, &b.estimate, sizeof(float)), 0) << "call " << k;
      ASSERT_EQ(std::memcmp(&a.collision, &b.collision, sizeof(pnt_collision)), 0) << "call " << k;
      ASSERT_EQ(a.rng_counter, b.rng_counter) << "call " << k;
    }
    EXPECT_GT(on.counts.probes, 0u);
    EXPECT_EQ(off.counts.probes, 0u);
    EXPECT_EQ(on.counts.evaluations, off.counts.evaluations + on.counts.probes);
    EXPECT_EQ(on.counts.exceeded, off.counts.exceeded);
    EXPECT_EQ(on.counts.segments, off.counts.segments);
    // probes go through pnt_recorder_record: the recorder's evaluation and
    // clamp counts are the estimator's alone
    pnt_recorder_counts c;
    pnt_recorder_get_counts(on_rec.get(), &c);
    EXPECT_EQ(c.evaluations, off.counts.evaluations);
    EXPECT_EQ(c.clamps, off.counts.exceeded);
  }
}

// With p = 1, one pass of rays through a constant medium (2 > 0.01) raises
// exactly the cells those rays cross; without probes most stay at 0.01.
TEST(TrackerProbes, RaiseEveryCrossedCellThatStaysAtInitialWithoutThem) {
  Medium med(0);
  auto rays = make_rays(med.m, 64, 5);
  std::set<uint32_t> crossed;
  uint32_t raised[2] = {0, 0};
  for (int probes = 0; probes < 2; ++probes) {
    Grid g = unit_grid(8, 0.01f);
    Recorder rec = recorder_of(g.get());
    pnt_tracker t = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, rec.get());
    t.probe_rate = probes ? 1.0f : 0.0f;
    for (size_t i = 0; i < rays.size(); ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, 8, uint32_t(i), 0, 0);
      float e;
      ASSERT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, rays[i].o, rays[i].d, 0, 1,
                                           &rng, &e),
                PNT_OK);
      if (probes) {
        pnt_segment_iterator it;
        pnt_segment s;
        pnt_segment_iterator_init(&it, g.get(), rays[i].o, rays[i].d, 0, 1);
        while (pnt_segment_iterator_next(&it, &s)) crossed.insert(s.cell);
      }
    }
    if (probes) {
      EXPECT_EQ(t.counts.probes, t.counts.segments) << "p = 1: one probe per segment";
      EXPECT_EQ(t.counts.probe_exceeded, t.counts.probes) << "2 > 0.01 at every probe";
    }
    pnt_pass_stats st;
    pnt_recorder *r = rec.get();
    ASSERT_EQ(pnt_grid_end_pass(g.get(), &r, 1, &st), PNT_OK);
    raised[probes] = st.cells_raised;
    if (probes) {
      for (uint32_t c = 0; c < pnt_grid_cell_count(g.get()); ++c)
        EXPECT_EQ(pnt_grid_majorant(g.get(), c) > 2.0f, crossed.count(c) == 1) << "cell " << c;
    }
  }
  std::printf("cells raised after one pass: %u without probes, %u with (%zu crossed)\n",
              raised[0], raised[1], crossed.size());
  EXPECT_EQ(raised[1], crossed.size());
  EXPECT_LT(raised[0], crossed.size() / 4);
}

// Probes happen only in PROGRESSIVE mode and only in segments still at the
// grid's initial majorant.
TEST(TrackerProbes, OnlyProgressiveAndOnlyAtTheInitialMajorant) {
  Medium med(0);
  auto rays = make_rays(med.m, 16, 6);
  Grid fresh = unit_grid(4, 0.01f), raised = unit_grid(4, 0.01f);
  ASSERT_EQ(pnt_grid_fill(raised.get(), 3.0f), PNT_OK);
  Recorder rec = recorder_of(fresh.get()), rec_raised = recorder_of(raised.get());
  for (auto mode : {PNT_MAJORANT_FIXED, PNT_MAJORANT_CLAMPED, PNT_MAJORANT_PROGRESSIVE}) {
    for (int g = 0; g < 2; ++g) {
      pnt_tracker t = make_tracker(g ? raised.get() : fresh.get(), &med.m, mode,
                                   g ? rec_raised.get() : rec.get());
      t.probe_rate = 5.0f;
      for (size_t i = 0; i < rays.size(); ++i) {
        pnt_rng rng;
        pnt_rng_init(&rng, 8, uint32_t(i), 0, 0);
        float e;
        pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, rays[i].o, rays[i].d, 0, 1, &rng, &e);
      }
      const bool expect = mode == PNT_MAJORANT_PROGRESSIVE && g == 0;
      EXPECT_EQ(t.counts.probes > 0, expect) << pnt_majorant_mode_name(mode) << " grid " << g;
    }
  }
}

// The share of probed initial segments follows min(1, rate / (1 + n)^decay)
// after n passes (within 4 binomial standard errors).
TEST(TrackerProbes, ProbabilityFollowsTheSchedule) {
  Grid g = unit_grid(4, 0.01f);
  Recorder rec = recorder_of(g.get());
  const TestRay r = [] {
    TestRay x;
    const float o[3] = {-0.1f, 0.13f, 0.21f}, d[3] = {1.2f, 0.7f, 0.5f};
    for (int k = 0; k < 3; ++k) x.o[k] = o[k], x.d[k] = d[k];
    return x;
  }();
  struct Case {
    float rate, decay;
    int passes;
  };
  for (Case c : {Case{1.0f, 1.0f, 0}, Case{0.3f, 2.0f, 1}, Case{0.5f, 0.0f, 2},
                 Case{1.0f, 1.0f, 3}, Case{2.0f, 0.5f, 8}}) {
    while (pnt_grid_pass_count(g.get()) < uint64_t(c.passes)) {
      pnt_recorder *rp = rec.get();
      ASSERT_EQ(pnt_grid_end_pass(g.get(), &rp, 1, nullptr), PNT_OK);
    }
    ASSERT_EQ(pnt_grid_pass_count(g.get()), uint64_t(c.passes)) << "cases in pass order";
    pnt_tracker t;
    pnt_tracker_init(&t, g.get(), faint_density, nullptr);
    t.mode = PNT_MAJORANT_PROGRESSIVE;
    t.recorder = rec.get();
    t.probe_rate = c.rate;
    t.probe_decay = c.decay;
    for (uint32_t i = 0; i < 3000; ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, 4, i, uint32_t(c.passes), 0);
      float e;
      pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, r.o, r.d, 0, 1, &rng, &e);
    }
    const double p = std::min(1.0, c.rate / std::pow(1.0 + c.passes, double(c.decay)));
    const double n = double(t.counts.segments), share = double(t.counts.probes) / n;
    std::printf("rate %g decay %g after %d passes: probed %.4f, expected %.4f\n", c.rate,
                c.decay, c.passes, share, p);
    EXPECT_LE(std::fabs(share - p), 4.0 * std::sqrt(p * (1.0 - p) / n) + 1e-12);
    EXPECT_EQ(t.counts.probe_exceeded, 0u);
  }
  EXPECT_EQ(pnt_recorder_exceeded_cells(rec.get()), 0u) << "0.005 never exceeds 0.01";
}

// Invalid densities met by probes are counted and never recorded.
TEST(TrackerProbes, InvalidDensitiesAreCountedAndNeverRecorded) {
  Grid g = unit_grid(2, 0.01f);
  Recorder rec = recorder_of(g.get());
  pnt_tracker t;
  pnt_tracker_init(&t, g.get(), nan_density, nullptr);
  t.mode = PNT_MAJORANT_PROGRESSIVE;
  t.recorder = rec.get();
  t.probe_rate = 1.0f;
  const float o[3] = {-0.5f, 0.5f, 0.5f}, d[3] = {1.0f, 0.0f, 0.0f};
  pnt_rng rng;
  pnt_rng_init(&rng, 3, 0, 0, 0);
  float e = 0;
  ASSERT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, o, d, 0, 2, &rng, &e), PNT_OK);
  EXPECT_EQ(t.counts.probes, 2u);  // the ray crosses two cells
  EXPECT_EQ(t.counts.invalid, t.counts.evaluations);
  pnt_pass_stats st;
  pnt_recorder *r = rec.get();
  ASSERT_EQ(pnt_grid_end_pass(g.get(), &r, 1, &st), PNT_OK);
  EXPECT_EQ(st.cells_raised, 0u);
  EXPECT_GE(st.invalid, t.counts.probes);
}

}  // namespace
