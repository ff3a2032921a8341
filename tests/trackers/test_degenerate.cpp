// SPDX-License-Identifier: Apache-2.0
// Property test: the trackers on degenerate rays and extreme densities.
// Every call returns within the documented work bound, and either PNT_OK
// with a finite result or an error status with estimate 0 / weight 0 — never
// OK with a non-finite or runaway result. Runs under ASan/UBSan in CI.
#include <gtest/gtest.h>

#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstring>

#include "tracker_test_util.h"

namespace {
// A density callback returning one fixed value everywhere.
float constant_density(void *user, const float *) { return *static_cast<float *>(user); }

const pnt_transmittance_estimator kEstimators[] = {
    PNT_ESTIMATOR_RATIO, PNT_ESTIMATOR_TRACK_LENGTH, PNT_ESTIMATOR_RESIDUAL_RATIO,
    PNT_ESTIMATOR_ADAPTIVE_RATIO};
const pnt_free_flight_method kFlights[] = {PNT_FREE_FLIGHT_DELTA,
                                           PNT_FREE_FLIGHT_WEIGHTED_DELTA};
const pnt_majorant_mode kModes[] = {PNT_MAJORANT_FIXED, PNT_MAJORANT_CLAMPED,
                                    PNT_MAJORANT_PROGRESSIVE};

struct Case {
  float origin[3], direction[3], t_min, t_max;
};

// Runs every estimator and sampler in every mode on one ray and density;
// returns how many calls stopped with an error.
int run_all(const Case &c, float density, float majorant) {
  Grid g = unit_grid(4, majorant);
  Recorder rec = recorder_of(g.get());
  int errors = 0;
  for (pnt_majorant_mode mode : kModes) {
    pnt_tracker tr;
    pnt_tracker_init(&tr, g.get(), constant_density, &density);
    tr.mode = mode;
    tr.recorder = rec.get();
    tr.probe_rate = 0.5f;
    pnt_rng rng;
    pnt_rng_init(&rng, 7, 1, 2, 3);
    for (pnt_transmittance_estimator e : kEstimators) {
      float T = -1.0f;
      pnt_status s = pnt_estimate_transmittance(&tr, e, c.origin, c.direction, c.t_min,
                                                c.t_max, &rng, &T);
      EXPECT_TRUE(std::isfinite(T)) << pnt_estimator_name(e) << " " << density;
      if (s != PNT_OK) {
        EXPECT_EQ(0.0f, T);
        EXPECT_STRNE("", pnt_last_error_message());
        ++errors;
      }
    }
    for (pnt_free_flight_method f : kFlights) {
      pnt_collision col;
      pnt_status s = pnt_sample_free_flight(&tr, f, c.origin, c.direction, c.t_min, c.t_max,
                                            &rng, &col);
      EXPECT_TRUE(std::isfinite(col.weight)) << pnt_free_flight_name(f) << " " << density;
      if (s != PNT_OK) {
        EXPECT_EQ(0, col.collided);
        EXPECT_EQ(0.0f, col.weight);
        ++errors;
      }
    }
    // Bounded: never more than a few times the bound in evaluations.
    EXPECT_LT(double(tr.counts.evaluations), 4.0 * 6 * PNT_TRACKER_MAX_EXPECTED_STEPS);
  }
  return errors;
}
}  // namespace

// The ray: all-zero direction, origin inside, t_max = +inf. It used
// to run 31 s and return OK with -inf; now every call stops at its first
// segment (infinite work) with TOO_LARGE.
TEST(TrackerDegenerate, ZeroDirectionInfiniteRangeStopsAtOnce) {
  const auto t0 = std::chrono::steady_clock::now();
  Case c = {{0.5f, 0.5f, 0.5f}, {0.0f, 0.0f, 0.0f}, 0.0f, INFINITY};
  EXPECT_EQ(3 * 6, run_all(c, 1.0f, 0.5f));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}

TEST(TrackerDegenerate, DenormalAndTinyDirections) {
  const float dirs[] = {FLT_TRUE_MIN, 1e-38f, 1e-20f};
  for (float d : dirs) {
    Case c = {{0.5f, 0.5f, 0.5f}, {d, 0.0f, -d}, 0.0f, INFINITY};
    EXPECT_EQ(3 * 6, run_all(c, 1.0f, 0.5f)) << d;
  }
  // A zero direction over a finite range is fine: the origin's cell only.
  Case ok = {{0.5f, 0.5f, 0.5f}, {0.0f, 0.0f, 0.0f}, 0.0f, 2.0f};
  EXPECT_EQ(0, run_all(ok, 0.25f, 0.5f));
}

// Outlier and invalid densities on an ordinary ray: no non-finite result;
// FIXED-mode weights that overflow are reported (OUT_OF_RANGE), not OK.
TEST(TrackerDegenerate, ExtremeDensitiesGiveFiniteResultsOrErrors) {
  Case c = {{-0.1f, 0.3f, 0.7f}, {1.0f, 0.1f, -0.2f}, 0.0f, 2.0f};
  const float densities[] = {0.0f, FLT_TRUE_MIN, 1e-30f, 1e8f, 1e30f, FLT_MAX,
                             INFINITY, -1.0f, NAN};
  for (float mu : densities) run_all(c, mu, 0.5f);
  // An outlier majorant itself: the work bound stops the call.
  EXPECT_GT(run_all(c, 1.0f, 1e30f), 0);
}
