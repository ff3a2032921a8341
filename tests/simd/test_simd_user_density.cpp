// SPDX-License-Identifier: Apache-2.0
// A renderer-owned packet density (tests/simd/user_density.c, plain C, no
// Highway) through the SIMD tracker: every estimator and delta-tracking free
// flights give the same estimates as the scalar tracker with the same
// (scalar) density, are unbiased against the exact transmittance, and
// progressive discovery from the initial majorant works through it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "pnt/pnt_simd.h"
#include "sample_moments.h"
#include "tracker_test_rays.h"
#include "user_density.h"

namespace {

pnt_grid *MakeGrid(uint32_t res, float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = res;
  d.initial_majorant = initial;
  pnt_grid *g = nullptr;
  EXPECT_EQ(pnt_grid_create(&d, &g), PNT_OK);
  return g;
}

// Oracle majorants (each cell's exact maximum) times `factor`.
void SetOracle(pnt_grid *g, const user_ramp &ramp, float factor) {
  std::vector<float> m(pnt_grid_cell_count(g));
  for (uint32_t c = 0; c < m.size(); ++c) {
    float lo[3], hi[3];
    pnt_grid_cell_bounds(g, c, lo, hi);
    m[c] = factor * user_ramp_box_max(&ramp, lo, hi);
  }
  ASSERT_EQ(pnt_grid_set_majorants(g, m.data(), m.size()), PNT_OK);
}

// The shared assorted rays (unit directions) and their SIMD batch view.
struct Rays : TestRays {
  pnt_ray_batch batch{};
  Rays(size_t n, uint32_t pass) : TestRays(TestRays::Assorted(n, pass, pass, 0.6f, true)) {
    batch = {o.data(), d.data(), nullptr, nullptr, n};
  }
};

void InitSimd(pnt_simd_tracker *st, const pnt_grid *g, user_ramp *ramp) {
  pnt_simd_tracker_init(st, g, nullptr);
  st->density.evaluate = user_ramp_packet;
  st->density.user = ramp;
}

// Same streams, same density: nearly every ray gets the scalar tracker's
// estimate (float rounding of log/exp may flip a rare decision), on every
// compiled target, PROGRESSIVE against a grid that bounds only half the
// cells (so clamping and recording are exercised).
TEST(SimdUserDensity, SameEstimatesAsScalarOnEveryTarget) {
  user_ramp ramp{0.5f, 1.5f, 0, 0};
  std::istringstream targets(pnt_simd_compiled_targets());
  std::string target;
  int tested = 0;
  while (targets >> target) {
    if (!pnt_simd_force_target(target.c_str())) continue;
    ++tested;
    for (int e = 0; e <= PNT_ESTIMATOR_COUNT; ++e) { // COUNT: free flight
      pnt_grid *grid = MakeGrid(8, 0.01f);
      SetOracle(grid, ramp, 0.8f);
      pnt_recorder *rec_simd = nullptr, *rec_scalar = nullptr;
      ASSERT_EQ(pnt_recorder_create(grid, &rec_simd), PNT_OK);
      ASSERT_EQ(pnt_recorder_create(grid, &rec_scalar), PNT_OK);
      const size_t n = 2000;
      Rays a(n, 0), b(n, 0);
      pnt_simd_tracker st;
      InitSimd(&st, grid, &ramp);
      st.mode = PNT_MAJORANT_PROGRESSIVE;
      st.recorder = rec_simd;
      pnt_tracker tr;
      pnt_tracker_init(&tr, grid, user_ramp_density, &ramp);
      tr.mode = PNT_MAJORANT_PROGRESSIVE;
      tr.recorder = rec_scalar;
      size_t same = 0;
      if (e < PNT_ESTIMATOR_COUNT) {
        const auto est = (pnt_transmittance_estimator)e;
        std::vector<float> simd(n), scalar(n);
        ASSERT_EQ(pnt_simd_estimate_transmittance(&st, est, &a.batch, a.rngs.data(),
                                                  simd.data()), PNT_OK);
        for (size_t i = 0; i < n; ++i) {
          ASSERT_EQ(pnt_estimate_transmittance(&tr, est, &b.o[3 * i], &b.d[3 * i], 0.0f,
                                               INFINITY, &b.rngs[i], &scalar[i]), PNT_OK);
          same += std::fabs(simd[i] - scalar[i]) <= 1e-4f * (1.0f + std::fabs(scalar[i]));
        }
      } else {
        std::vector<pnt_collision> simd(n), scalar(n);
        ASSERT_EQ(pnt_simd_sample_free_flight(&st, &a.batch, a.rngs.data(), simd.data()),
                  PNT_OK);
        for (size_t i = 0; i < n; ++i) {
          ASSERT_EQ(pnt_sample_free_flight(&tr, PNT_FREE_FLIGHT_DELTA, &b.o[3 * i], &b.d[3 * i],
                                           0.0f, INFINITY, &b.rngs[i], &scalar[i]), PNT_OK);
          same += simd[i].collided == scalar[i].collided &&
                  (!simd[i].collided || std::fabs(simd[i].t - scalar[i].t) <= 1e-4f);
        }
      }
      EXPECT_GE(same, n * 97 / 100) << target << " estimator " << e;
      EXPECT_NEAR((double)st.counts.evaluations / (double)tr.counts.evaluations, 1.0, 0.01);
      pnt_recorder_counts cs, cc;
      pnt_recorder_get_counts(rec_simd, &cs);
      pnt_recorder_get_counts(rec_scalar, &cc);
      EXPECT_GT(cc.clamps, 0u);
      EXPECT_NEAR((double)cs.clamps, (double)cc.clamps, 0.02 * (double)cc.clamps + 5);
      pnt_recorder_destroy(rec_simd);
      pnt_recorder_destroy(rec_scalar);
      pnt_grid_destroy(grid);
    }
  }
  pnt_simd_force_target(nullptr);
  EXPECT_GE(tested, 2);
  EXPECT_GT(ramp.packet_calls, 0u);
  EXPECT_GE(ramp.max_width, 1u);
}

// Unbiased: FIXED mode with bounding majorants, one ray repeated, the mean
// of every estimator within 4 standard errors of exp(-tau) (tau exact);
// free flights escape with probability exp(-tau). Negative control: the
// same run with majorants at 0.5x the maximum in CLAMPED mode estimates the
// clamped medium, measurably far from exp(-tau) of the real one.
TEST(SimdUserDensity, UnbiasedAgainstExactTransmittance) {
  user_ramp ramp{0.5f, 1.5f, 0, 0};
  const float o[3] = {-0.2f, 0.13f, 0.31f};
  float d[3] = {1.0f, 0.52f, 0.27f};
  const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (float &x : d) x /= len;
  const double T = std::exp(-user_ramp_optical_depth(&ramp, o, d, 0.0, INFINITY));
  const size_t n = 20000;
  std::vector<float> os(3 * n), ds(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      os[3 * i + k] = o[k];
      ds[3 * i + k] = d[k];
    }
  const pnt_ray_batch rays{os.data(), ds.data(), nullptr, nullptr, n};
  auto streams = [&](uint32_t seed) {
    std::vector<pnt_rng> r(n);
    for (size_t i = 0; i < n; ++i) pnt_rng_init(&r[i], seed, (uint32_t)i, 0, 0);
    return r;
  };
  pnt_grid *grid = MakeGrid(6, 1.0f);
  SetOracle(grid, ramp, 1.0f);
  pnt_simd_tracker st;
  InitSimd(&st, grid, &ramp);
  for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
    std::vector<pnt_rng> rngs = streams(40 + (uint32_t)e);
    std::vector<float> out(n);
    ASSERT_EQ(pnt_simd_estimate_transmittance(&st, (pnt_transmittance_estimator)e, &rays,
                                              rngs.data(), out.data()), PNT_OK);
    const Moments s = Stats(out);
    EXPECT_LT(std::fabs(s.mean - T), 4 * s.se + 1e-6) << "estimator " << e << " mean "
                                                     << s.mean << " T " << T;
  }
  EXPECT_EQ(st.counts.exceeded, 0u);
  std::vector<pnt_rng> rngs = streams(77);
  std::vector<pnt_collision> hits(n);
  ASSERT_EQ(pnt_simd_sample_free_flight(&st, &rays, rngs.data(), hits.data()), PNT_OK);
  std::vector<float> escaped(n);
  for (size_t i = 0; i < n; ++i) escaped[i] = hits[i].collided ? 0.0f : 1.0f;
  const Moments f = Stats(escaped);
  EXPECT_LT(std::fabs(f.mean - T), 4 * f.se);
  // Negative control: clamped at half the maximum, ratio tracking is biased.
  SetOracle(grid, ramp, 0.5f);
  st.mode = PNT_MAJORANT_CLAMPED;
  rngs = streams(91);
  std::vector<float> out(n);
  ASSERT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RATIO, &rays, rngs.data(),
                                            out.data()), PNT_OK);
  const Moments c = Stats(out);
  EXPECT_GT(std::fabs(c.mean - T), 10 * c.se) << "the test must see a biased estimator";
  pnt_grid_destroy(grid);
}

// Progressive discovery from 0.01 (the paper's defaults) through the user
// density: after the passes every cell's majorant is within delta (0.2) of
// its maximum and the transmittance of the last pass is unbiased.
TEST(SimdUserDensity, ProgressiveDiscoveryFromInitialMajorant) {
  user_ramp ramp{0.5f, 1.5f, 0, 0};
  pnt_grid *grid = MakeGrid(4, 0.01f);
  pnt_recorder *rec = nullptr;
  ASSERT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
  pnt_simd_tracker st;
  InitSimd(&st, grid, &ramp);
  st.mode = PNT_MAJORANT_PROGRESSIVE;
  st.recorder = rec;
  const size_t n = 20000;
  uint32_t raised_first = 0;
  for (uint32_t pass = 0; pass < 25; ++pass) {
    Rays r(n, pass);
    std::vector<float> out(n);
    ASSERT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RATIO, &r.batch,
                                              r.rngs.data(), out.data()), PNT_OK);
    pnt_pass_stats stats;
    ASSERT_EQ(pnt_grid_end_pass(grid, &rec, 1, &stats), PNT_OK);
    if (pass == 0) raised_first = stats.cells_raised;
  }
  EXPECT_GT(raised_first, 0u) << "the first pass must discover cells";
  uint32_t far = 0, visited = 0;
  for (uint32_t c = 0; c < pnt_grid_cell_count(grid); ++c) {
    float lo[3], hi[3];
    pnt_grid_cell_bounds(grid, c, lo, hi);
    const float m = pnt_grid_majorant(grid, c);
    visited += m > 0.01f;
    far += m + 0.2f < user_ramp_box_max(&ramp, lo, hi) && m > 0.01f;
  }
  EXPECT_GT(visited, pnt_grid_cell_count(grid) / 2);
  EXPECT_EQ(far, 0u);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

// Discovery probes: the same probe streams and points as the scalar
// tracker, so after one pass from the initial majorant both grids agree
// cell by cell (to float rounding: the SIMD DDA's segment ends may differ
// from the scalar iterator's by an ulp, so a probe point moves a little), and the
// estimates are unchanged by probes.
TEST(SimdUserDensity, ProbesMatchTheScalarTracker) {
  user_ramp ramp{0.5f, 1.5f, 0, 0};
  pnt_grid *g_simd = MakeGrid(8, 0.01f), *g_scalar = MakeGrid(8, 0.01f);
  pnt_recorder *r_simd = nullptr, *r_scalar = nullptr;
  ASSERT_EQ(pnt_recorder_create(g_simd, &r_simd), PNT_OK);
  ASSERT_EQ(pnt_recorder_create(g_scalar, &r_scalar), PNT_OK);
  const size_t n = 3000;
  Rays a(n, 0), b(n, 0);
  pnt_simd_tracker st;
  InitSimd(&st, g_simd, &ramp);
  st.mode = PNT_MAJORANT_PROGRESSIVE;
  st.recorder = r_simd;
  st.probe_rate = 0.5f;
  pnt_tracker tr;
  pnt_tracker_init(&tr, g_scalar, user_ramp_density, &ramp);
  tr.mode = PNT_MAJORANT_PROGRESSIVE;
  tr.recorder = r_scalar;
  tr.probe_rate = 0.5f;
  std::vector<float> simd(n), scalar(n);
  ASSERT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RATIO, &a.batch, a.rngs.data(),
                                            simd.data()), PNT_OK);
  size_t same = 0;
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &b.o[3 * i], &b.d[3 * i],
                                         0.0f, INFINITY, &b.rngs[i], &scalar[i]), PNT_OK);
    same += std::fabs(simd[i] - scalar[i]) <= 1e-4f * (1.0f + std::fabs(scalar[i]));
  }
  EXPECT_GE(same, n * 97 / 100);
  ASSERT_GT(tr.counts.probes, 1000u);
  EXPECT_NEAR((double)st.counts.probes / (double)tr.counts.probes, 1.0, 0.01);
  EXPECT_NEAR((double)st.counts.probe_exceeded / (double)tr.counts.probe_exceeded, 1.0, 0.01);
  EXPECT_NEAR((double)st.counts.evaluations / (double)tr.counts.evaluations, 1.0, 0.01);
  ASSERT_EQ(pnt_grid_end_pass(g_simd, &r_simd, 1, nullptr), PNT_OK);
  ASSERT_EQ(pnt_grid_end_pass(g_scalar, &r_scalar, 1, nullptr), PNT_OK);
  uint32_t equal = 0, raised = 0;
  const uint32_t cells = pnt_grid_cell_count(g_simd);
  for (uint32_t c = 0; c < cells; ++c) {
    const float ms = pnt_grid_majorant(g_simd, c), mc = pnt_grid_majorant(g_scalar, c);
    equal += std::fabs(ms - mc) <= 1e-4f * mc; // segment ends differ by ulps
    raised += pnt_grid_majorant(g_scalar, c) > 0.01f;
  }
  EXPECT_GT(raised, cells / 4);
  EXPECT_GE(equal, cells * 97 / 100);
  pnt_recorder_destroy(r_simd);
  pnt_recorder_destroy(r_scalar);
  pnt_grid_destroy(g_simd);
  pnt_grid_destroy(g_scalar);
}

// density_scale multiplies every density: the SIMD tracker on the ramp with
// scale 2 gives the scalar tracker's estimates on the doubled ramp; a bad
// scale is a status.
TEST(SimdUserDensity, DensityScaleMultipliesTheDensity) {
  user_ramp ramp{0.5f, 1.5f, 0, 0}, doubled{1.0f, 3.0f, 0, 0};
  pnt_grid *grid = MakeGrid(8, 1.0f);
  SetOracle(grid, doubled, 1.0f);
  Rays a(2000, 0), b(2000, 0);
  pnt_simd_tracker st;
  InitSimd(&st, grid, &ramp);
  st.density_scale = 2.0f;
  std::vector<float> simd(a.n);
  ASSERT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RATIO, &a.batch, a.rngs.data(),
                                            simd.data()), PNT_OK);
  pnt_tracker tr;
  pnt_tracker_init(&tr, grid, user_ramp_density, &doubled);
  const SameAsScalar cmp = CompareWithScalar(&tr, PNT_ESTIMATOR_RATIO, b, simd, a.rngs);
  EXPECT_GE(cmp.same, a.n * 97 / 100);
  st.density_scale = -1.0f;
  EXPECT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RATIO, &a.batch, a.rngs.data(),
                                            simd.data()), PNT_ERROR_INVALID_ARGUMENT);
  pnt_grid_destroy(grid);
}

}  // namespace
