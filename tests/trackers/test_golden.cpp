// SPDX-License-Identifier: Apache-2.0
// The scalar tracker's outputs are bit-identical to digests recorded before
// the tracking maths moved into the kernel specification (pnt_kernel_spec.h):
// every estimator and free-flight method, every mode (PROGRESSIVE with
// discovery probes, then the learned majorants of one pass end), on the
// standard and hard media with invalid densities mixed in. A digest that
// differs means the refactor changed a result.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pnt/pnt_media.h>
#include <pnt/pnt_trackers.h>

#include "golden_trackers.h"
#include "tracker_test_rays.h"

namespace {

// One (medium, mode) case: all estimators then both free-flight methods on
// 400 assorted rays, the streams carried from call to call.
uint64_t ScalarDigest(int medium_index, pnt_majorant_mode mode) {
  GoldenMedium med(medium_index);
  GoldenDensity gd{pnt_medium_density_fn, &med.m};
  pnt_grid *grid = MakeGoldenGrid();
  pnt_recorder *rec = nullptr;
  EXPECT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
  pnt_tracker tr;
  pnt_tracker_init(&tr, grid, GoldenDensityFn, &gd);
  tr.mode = mode;
  if (mode == PNT_MAJORANT_PROGRESSIVE) {
    tr.recorder = rec;
    tr.probe_rate = 0.5f;
  }
  TestRays rays = TestRays::Assorted(400, 3, 1, 1.2f, false);
  GoldenHash h;
  for (int pass = 0; pass < 2; ++pass) {
    tr.walk_on = pass == 0;
    for (int e = 0; e < kGoldenEstimators; ++e) {
      for (size_t i = 0; i < rays.n; ++i) {
        float est = -1.0f;
        const pnt_status st = pnt_estimate_transmittance(
            &tr, (pnt_transmittance_estimator)e, &rays.o[3 * i], &rays.d[3 * i], 0.0f,
            i % 5 == 0 ? 1.1f : INFINITY, &rays.rngs[i], &est);
        h.Add(st);
        h.Add(est);
      }
    }
    for (int f = PNT_FREE_FLIGHT_DELTA; f <= PNT_FREE_FLIGHT_WEIGHTED_DELTA; ++f) {
      for (size_t i = 0; i < rays.n; ++i) {
        pnt_collision c;
        const pnt_status st =
            pnt_sample_free_flight(&tr, (pnt_free_flight_method)f, &rays.o[3 * i],
                                   &rays.d[3 * i], 0.0f, INFINITY, &rays.rngs[i], &c);
        h.Add(st);
        h.Collision(c);
      }
    }
    if (mode == PNT_MAJORANT_PROGRESSIVE) {
      pnt_pass_stats stats;
      EXPECT_EQ(pnt_grid_end_pass(grid, &rec, 1, &stats), PNT_OK);
      h.Bytes(pnt_grid_majorants(grid), sizeof(float) * pnt_grid_cell_count(grid));
    }
  }
  h.AddAll(rays.rngs);
  h.Counts(tr.counts);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
  return h.h;
}

constexpr int kMedia = PNT_MEDIUM_STANDARD_COUNT + PNT_MEDIUM_HARD_COUNT;

// Recorded with the scalar tracker before the kernel specification.
const uint64_t kScalarGolden[kMedia][3] = {
#include "golden_scalar.inc"
};

TEST(TrackerGolden, ScalarOutputsBitIdenticalToRecorded) {
  std::string table;
  for (int m = 0; m < kMedia; ++m) {
    table += "{";
    for (int mode = 0; mode < 3; ++mode) {
      const uint64_t d = ScalarDigest(m, (pnt_majorant_mode)mode);
      table += GoldenTableEntry(d);
      EXPECT_EQ(d, kScalarGolden[m][mode]) << "medium " << m << " mode "
                                           << pnt_majorant_mode_name((pnt_majorant_mode)mode);
    }
    table += "},\n";
  }
  GoldenPrintTable(table);
}

} // namespace

namespace {

// The names come from the kernel header's lists: parse inverts name, and
// anything else (NULL, "", a prefix, "unknown") is refused unchanged.
TEST(TrackerNames, ParseInvertsNameAndRefusesOthers) {
  for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
    pnt_transmittance_estimator out = PNT_ESTIMATOR_RATIO;
    const char *name = pnt_estimator_name((pnt_transmittance_estimator)e);
    EXPECT_EQ(pnt_estimator_parse(name, &out), 1) << name;
    EXPECT_EQ((int)out, e);
  }
  for (const char *bad : {"", "rat", "ratios", "unknown", "Ratio"}) {
    pnt_transmittance_estimator out = PNT_ESTIMATOR_TRACK_LENGTH;
    EXPECT_EQ(pnt_estimator_parse(bad, &out), 0) << bad;
    EXPECT_EQ(out, PNT_ESTIMATOR_TRACK_LENGTH);
  }
  pnt_transmittance_estimator out = PNT_ESTIMATOR_RATIO;
  EXPECT_EQ(pnt_estimator_parse(nullptr, &out), 0);
  EXPECT_EQ(pnt_estimator_parse("ratio", nullptr), 0);
  EXPECT_STREQ(pnt_k_estimator_name(PNT_ESTIMATOR_COUNT), "unknown");
  EXPECT_STREQ(pnt_majorant_mode_name(PNT_MAJORANT_PROGRESSIVE), "progressive");
  EXPECT_STREQ(pnt_free_flight_name(PNT_FREE_FLIGHT_WEIGHTED_DELTA), "weighted-delta");
  EXPECT_STREQ(pnt_medium_kind_name(PNT_MEDIUM_CLOUD), "cloud");
  EXPECT_STREQ(pnt_k_medium_name(-1), "unknown");
}

} // namespace
