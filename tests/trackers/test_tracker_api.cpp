// SPDX-License-Identifier: Apache-2.0
// The tracker API: input checks, invalid densities, edge rays, counters,
// determinism, walk-on vs stop, collision records. Light enough for the
// sanitizer builds.
#include "tracker_test_util.h"

#include <gtest/gtest.h>

#include <cstring>

namespace {

float nan_density(void *, const float *) { return NAN; }
float negative_density(void *, const float *) { return -1.0f; }
float inf_density(void *, const float *) { return INFINITY; }

// Out-of-range enum values, through a variable (no constant conversion).
volatile int kBadEnum = 99;

const float kO[3] = {-0.5f, 0.5f, 0.5f}, kD[3] = {1.0f, 0.0f, 0.0f};

TEST(TrackerApi, ValidateRejectsBadTrackers) {
  Medium med(0);
  Grid g = unit_grid(4, 3.0f), other = unit_grid(4, 3.0f);
  Recorder rec = recorder_of(other.get());
  EXPECT_EQ(pnt_tracker_validate(nullptr), PNT_ERROR_INVALID_ARGUMENT);
  pnt_tracker t = make_tracker(nullptr, &med.m);
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_STRNE(pnt_last_error_message(), "");
  t = make_tracker(g.get(), &med.m);
  t.density = nullptr;
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
  t = make_tracker(g.get(), &med.m);
  t.mode = pnt_majorant_mode(kBadEnum);
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
  t = make_tracker(g.get(), &med.m);
  t.adaptive_floor = 0.0f;
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
  t.adaptive_floor = NAN;
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
  t = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, nullptr);
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_INVALID_ARGUMENT);
  t.recorder = rec.get();
  EXPECT_EQ(pnt_tracker_validate(&t), PNT_ERROR_MISMATCH);
  float e = 5.0f;
  pnt_rng rng;
  pnt_rng_init(&rng, 1, 0, 0, 0);
  EXPECT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, kO, kD, 0, 2, &rng, &e),
            PNT_ERROR_MISMATCH);
  EXPECT_EQ(e, 0.0f);
}

TEST(TrackerApi, BadRaysAndArgumentsReturnStatusNotCrash) {
  Medium med(0);
  Grid g = unit_grid(4, 3.0f);
  pnt_tracker t = make_tracker(g.get(), &med.m);
  pnt_rng rng;
  pnt_rng_init(&rng, 1, 0, 0, 0);
  float e = 5.0f;
  const float bad[3] = {NAN, 0, 0};
  EXPECT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, bad, kD, 0, 1, &rng, &e),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(e, 0.0f);
  EXPECT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, kO, kD, 1, 0, &rng, &e),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_estimate_transmittance(&t, pnt_transmittance_estimator(kBadEnum), kO, kD, 0, 1, &rng, &e),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, kO, kD, 0, 1, nullptr, &e),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, kO, kD, 0, 1, &rng, nullptr),
            PNT_ERROR_INVALID_ARGUMENT);
  pnt_collision c;
  EXPECT_EQ(pnt_sample_free_flight(&t, pnt_free_flight_method(kBadEnum), kO, kD, 0, 1, &rng, &c),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(c.collided, 0);
  EXPECT_EQ(c.weight, 0.0f);
  EXPECT_EQ(pnt_sample_free_flight(&t, PNT_FREE_FLIGHT_DELTA, kO, kD, 0, 1, &rng, nullptr),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t.counts.evaluations, 0u);
}

TEST(TrackerApi, RayMissingTheBoxHasTransmittanceOneAndCostsNothing) {
  Medium med(0);
  Grid g = unit_grid(4, 3.0f);
  pnt_tracker t = make_tracker(g.get(), &med.m);
  const float o[3] = {-1, 2, 0.5f};
  for (int est = 0; est < PNT_ESTIMATOR_COUNT; ++est) {
    pnt_rng rng;
    pnt_rng_init(&rng, 1, 0, 0, 0);
    float e = 0;
    ASSERT_EQ(pnt_estimate_transmittance(&t, pnt_transmittance_estimator(est), o, kD, 0,
                                         INFINITY, &rng, &e),
              PNT_OK);
    EXPECT_EQ(e, 1.0f);
  }
  pnt_rng rng;
  pnt_rng_init(&rng, 1, 0, 0, 0);
  pnt_collision c;
  ASSERT_EQ(pnt_sample_free_flight(&t, PNT_FREE_FLIGHT_DELTA, o, kD, 0, 5, &rng, &c), PNT_OK);
  EXPECT_EQ(c.collided, 0);
  EXPECT_EQ(c.weight, 1.0f);
  EXPECT_EQ(c.t, 5.0f);
  EXPECT_EQ(t.counts.evaluations, 0u);
}

TEST(TrackerApi, InvalidDensitiesAreCountedAndSanitised) {
  Grid g = unit_grid(2, 2.0f);
  Recorder rec = recorder_of(g.get());
  for (auto mode : {PNT_MAJORANT_FIXED, PNT_MAJORANT_CLAMPED, PNT_MAJORANT_PROGRESSIVE}) {
    pnt_tracker t;
    pnt_tracker_init(&t, g.get(), nan_density, nullptr);
    t.mode = mode;
    t.recorder = rec.get();
    pnt_rng rng;
    pnt_rng_init(&rng, 3, 0, 0, 0);
    float e = 0;
    ASSERT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, kO, kD, 0, 2, &rng, &e), PNT_OK);
    EXPECT_EQ(e, 1.0f);  // NaN behaves as empty space
    EXPECT_GT(t.counts.invalid, 0u);
    EXPECT_EQ(t.counts.invalid, t.counts.evaluations);
    t.density = negative_density;
    ASSERT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_ADAPTIVE_RATIO, kO, kD, 0, 2, &rng, &e),
              PNT_OK);
    EXPECT_EQ(e, 1.0f);
    t.density = inf_density;
    t.walk_on = 0;
    ASSERT_EQ(pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, kO, kD, 0, 2, &rng, &e), PNT_OK);
    EXPECT_EQ(e, 0.0f);  // +Inf -> the majorant: ratio weight 0
    EXPECT_TRUE(std::isfinite(e));
  }
  pnt_pass_stats st;
  ASSERT_EQ(pnt_grid_end_pass(g.get(), nullptr, 0, &st), PNT_OK);
  pnt_recorder *r = rec.get();
  ASSERT_EQ(pnt_grid_end_pass(g.get(), &r, 1, &st), PNT_OK);
  EXPECT_EQ(st.cells_raised, 0u) << "invalid densities never raise a majorant";
}

TEST(TrackerApi, SameStreamSameEstimate) {
  Medium med(3);
  Grid g = bounding_grid(med.m, 8);
  pnt_tracker t = make_tracker(g.get(), &med.m);
  for (int est = 0; est < PNT_ESTIMATOR_COUNT; ++est) {
    float a, b;
    pnt_rng r1, r2;
    pnt_rng_init(&r1, 9, 4, 2, 0);
    pnt_rng_init(&r2, 9, 4, 2, 0);
    const float o[3] = {0.1f, 0.2f, 0.3f}, d[3] = {0.8f, 0.5f, 0.4f};
    pnt_estimate_transmittance(&t, pnt_transmittance_estimator(est), o, d, 0, 1, &r1, &a);
    pnt_estimate_transmittance(&t, pnt_transmittance_estimator(est), o, d, 0, 1, &r2, &b);
    EXPECT_EQ(a, b);
  }
}

TEST(TrackerApi, ProgressiveCountsMatchTheRecorder) {
  Medium med(2);
  Grid g = unit_grid(8, 0.5f);
  Recorder rec = recorder_of(g.get());
  pnt_tracker t = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, rec.get());
  auto rays = make_rays(med.m, 16, 4);
  for (size_t i = 0; i < 400; ++i) {
    pnt_rng rng;
    pnt_rng_init(&rng, 1, uint32_t(i), 0, 0);
    float e;
    const TestRay &r = rays[i % rays.size()];
    pnt_estimate_transmittance(&t, pnt_transmittance_estimator(i % 4), r.o, r.d, 0, 1, &rng, &e);
  }
  pnt_recorder_counts c;
  pnt_recorder_get_counts(rec.get(), &c);
  EXPECT_EQ(c.evaluations, t.counts.evaluations);
  EXPECT_EQ(c.clamps, t.counts.exceeded);
  EXPECT_GT(c.clamps, 0u);
  pnt_pass_stats st;
  pnt_recorder *r = rec.get();
  ASSERT_EQ(pnt_grid_end_pass(g.get(), &r, 1, &st), PNT_OK);
  EXPECT_GT(st.cells_raised, 0u);
}

TEST(TrackerApi, WalkOnCostsEvaluationsAndFindsMoreExcessStopDoesNot) {
  Medium med(2);
  Grid g = unit_grid(8, 0.3f);
  auto rays = make_rays(med.m, 32, 8);
  uint64_t evals[2], cells[2];
  for (int walk = 0; walk < 2; ++walk) {
    Recorder rec = recorder_of(g.get());
    pnt_tracker t = make_tracker(g.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, rec.get());
    t.walk_on = walk;
    for (size_t i = 0; i < 2000; ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, 2, uint32_t(i), 0, 0);
      float e;
      const TestRay &r = rays[i % rays.size()];
      pnt_estimate_transmittance(&t, PNT_ESTIMATOR_RATIO, r.o, r.d, 0, 1, &rng, &e);
    }
    evals[walk] = t.counts.evaluations;
    cells[walk] = pnt_recorder_exceeded_cells(rec.get());
  }
  EXPECT_LT(evals[0], evals[1]);
  EXPECT_LE(cells[0], cells[1]);
}

TEST(TrackerApi, ClampedCollisionIsRealAndRecordsTheClampedDensity) {
  Medium med(0);                     // mu = 2 everywhere
  Grid g = unit_grid(2, 0.5f);       // majorant 0.5 < 2: every point clamps
  pnt_tracker t = make_tracker(g.get(), &med.m, PNT_MAJORANT_CLAMPED);
  int collided = 0;
  for (uint32_t i = 0; i < 200; ++i) {
    pnt_rng rng;
    pnt_rng_init(&rng, 4, i, 0, 0);
    pnt_collision c;
    ASSERT_EQ(pnt_sample_free_flight(&t, PNT_FREE_FLIGHT_DELTA, kO, kD, 0, 2, &rng, &c), PNT_OK);
    if (!c.collided) continue;
    ++collided;
    EXPECT_EQ(c.clamped, 1);
    EXPECT_EQ(c.density, 0.5f);
    EXPECT_EQ(c.majorant, 0.5f);
    EXPECT_EQ(c.weight, 1.0f);
    EXPECT_FLOAT_EQ(c.point[0], kO[0] + c.t * kD[0]);
    EXPECT_GE(c.t, 0.5f);  // the box starts at t = 0.5
  }
  EXPECT_GT(collided, 0);
  // every tentative point collided: evaluations == collisions
  EXPECT_EQ(t.counts.evaluations, uint64_t(collided));
}

TEST(TrackerApi, NamesAreConstant) {
  EXPECT_STREQ(pnt_estimator_name(PNT_ESTIMATOR_ADAPTIVE_RATIO), "adaptive-ratio");
  EXPECT_STREQ(pnt_estimator_name(pnt_transmittance_estimator(kBadEnum)), "unknown");
  EXPECT_STREQ(pnt_majorant_mode_name(PNT_MAJORANT_PROGRESSIVE), "progressive");
  EXPECT_STREQ(pnt_free_flight_name(PNT_FREE_FLIGHT_WEIGHTED_DELTA), "weighted-delta");
}

// A small unbiasedness check that also runs under the sanitizers.
TEST(TrackerApi, SmallUnbiasednessSmokeTest) {
  Medium med(3);
  Grid g = bounding_grid(med.m, 8);
  auto rays = make_rays(med.m, 16, 12);
  auto T = transmittances(rays);
  for (int est = 0; est < PNT_ESTIMATOR_COUNT; ++est) {
    pnt_tracker t = make_tracker(g.get(), &med.m);
    RunResult r = run_transmittance(t, pnt_transmittance_estimator(est), rays, T, 3000, 17);
    EXPECT_LT(std::fabs(r.d.mean), 4.0 * r.d.stderr_() + 1e-9);
  }
}

}  // namespace
