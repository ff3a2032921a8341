// SPDX-License-Identifier: Apache-2.0
// The SIMD tracker's residual ratio tracking over a grid's learned control
// (pnt_grid_enable_control): the scalar rule lane by lane (same clamp into
// [floor, majorant], same records, same random streams) on every compiled
// Highway target, unbiased against the exact transmittance of the clamped
// medium, and nothing changed on grids without a control.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "golden_trackers.h"
#include "pnt/pnt_simd.h"
#include "sample_moments.h"
#include "tracker_test_rays.h"

namespace {

std::vector<std::string> CompiledTargets() {
  std::istringstream in(pnt_simd_compiled_targets());
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

// A grid without a control: every estimator's estimates, streams, counts
// and recorder maxima on a fixed non-bounding majorant field, hashed. The
// table holds the hashes of the build before the learned control existed
// (GCC 12, x86-64): the no-control path must stay bit-identical. A target
// not in the table (another ISA) is reported and skipped.
uint64_t NoControlHash(uint32_t medium_index) {
  pnt_medium med;
  std::vector<float> voxels(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  EXPECT_EQ(pnt_medium_standard(medium_index, &med, voxels.data()), PNT_OK);
  pnt_grid_desc gd;
  pnt_grid_desc_init(&gd);
  gd.resolution[0] = gd.resolution[1] = gd.resolution[2] = 12;
  pnt_grid *grid = nullptr;
  EXPECT_EQ(pnt_grid_create(&gd, &grid), PNT_OK);
  std::vector<float> maj(pnt_grid_cell_count(grid));
  for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.3f + 0.45f * (float)(c % 7);
  EXPECT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
  GoldenHash f;  // FNV-1a over the raw bytes
  for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
    pnt_recorder *rec = nullptr;
    EXPECT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
    const TestRays start = TestRays::Assorted(1500, 3, 1, 1.0f, false);
    std::vector<pnt_rng> rngs = start.rngs;
    pnt_ray_batch rays{start.o.data(), start.d.data(), nullptr, nullptr, start.n};
    pnt_simd_tracker st;
    pnt_simd_tracker_init(&st, grid, &med);
    st.mode = PNT_MAJORANT_PROGRESSIVE;
    st.recorder = rec;
    std::vector<float> out(start.n);
    EXPECT_EQ(pnt_simd_estimate_transmittance(&st, (pnt_transmittance_estimator)e, &rays,
                                              rngs.data(), out.data()), PNT_OK);
    f.Bytes(out.data(), out.size() * sizeof(float));
    for (const pnt_rng &r : rngs) f.Bytes(&r.counter, sizeof r.counter);
    f.Bytes(&st.counts.evaluations, sizeof st.counts.evaluations);
    f.Bytes(&st.counts.exceeded, sizeof st.counts.exceeded);
    f.Bytes(&st.counts.segments, sizeof st.counts.segments);
    std::vector<float> dense(maj.size(), 0.0f);
    EXPECT_EQ(pnt_recorder_export_dense(rec, dense.data(), dense.size()), PNT_OK);
    f.Bytes(dense.data(), dense.size() * sizeof(float));
    pnt_recorder_destroy(rec);
  }
  pnt_grid_destroy(grid);
  return f.h;
}

struct Golden {
  const char *target;
  uint32_t medium;
  uint64_t hash;
};
const Golden kGolden[] = {
    {"AVX2", 4u, 0x04a104936aab5bd4ull},   {"AVX2", 5u, 0x5386986e937442dbull},
    {"SSE4", 4u, 0x8d5bba99658633ecull},   {"SSE4", 5u, 0xe564ededd03495d3ull},
    {"SSSE3", 4u, 0x8d5bba99658633ecull},  {"SSSE3", 5u, 0xe564ededd03495d3ull},
    {"SCALAR", 4u, 0x8d5bba99658633ecull}, {"SCALAR", 5u, 0xe564ededd03495d3ull},
};

TEST(SimdResidualControl, GridWithoutControlIsBitIdenticalToBefore) {
  int checked = 0;
  for (const std::string &target : CompiledTargets()) {
    if (!pnt_simd_force_target(target.c_str())) continue;
    for (uint32_t medium : {4u, 5u}) {
      const uint64_t h = NoControlHash(medium);
      const Golden *g = nullptr;
      for (const Golden &k : kGolden)
        if (target == k.target && medium == k.medium) g = &k;
      if (!g) {
        std::printf("no recorded hash: {\"%s\", %uu, 0x%016" PRIx64 "ull}\n", target.c_str(),
                    medium, h);
        continue;
      }
      EXPECT_EQ(h, g->hash) << target << " medium " << medium;
      ++checked;
    }
  }
  pnt_simd_force_target(nullptr);
  if (checked == 0) GTEST_SKIP() << "no recorded hash for this machine's targets";
}

// ---- The learned control ------------------------------------------------

// A standard (0..5) or hard (6..8: shell, peaks, core) test medium.
struct TestMedium {
  pnt_medium m;
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_HARD_VOXEL_COUNT);
  std::string name;
  explicit TestMedium(uint32_t index) {
    if (index < PNT_MEDIUM_STANDARD_COUNT) {
      EXPECT_EQ(pnt_medium_standard(index, &m, voxels.data()), PNT_OK);
      name = pnt_medium_kind_name(m.kind);
    } else {
      EXPECT_EQ(pnt_medium_hard(index - PNT_MEDIUM_STANDARD_COUNT, &m, voxels.data()), PNT_OK);
      name = pnt_medium_hard_name(index - PNT_MEDIUM_STANDARD_COUNT);
    }
  }
};
constexpr uint32_t kMediumCount = PNT_MEDIUM_STANDARD_COUNT + PNT_MEDIUM_HARD_COUNT;

// An 8^3 grid over the unit box with a learned control, its majorants set
// to the medium's cell maxima (an oracle; the cloud's an estimate), then
// `passes` progressive passes of the SIMD residual tracker over assorted
// rays, so the control and floor have evidence.
pnt_grid *LearnedControlGrid(const pnt_medium &m, int passes) {
  pnt_grid_desc gd;
  pnt_grid_desc_init(&gd);
  gd.resolution[0] = gd.resolution[1] = gd.resolution[2] = 8;
  pnt_grid *grid = nullptr;
  EXPECT_EQ(pnt_grid_create(&gd, &grid), PNT_OK);
  EXPECT_EQ(pnt_grid_enable_control(grid), PNT_OK) << pnt_last_error_message();
  EXPECT_EQ(pnt_medium_fill_oracle_grid(&m, grid, 1e-5f, 0.01f, nullptr), PNT_OK);
  pnt_recorder *rec = nullptr;
  EXPECT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
  for (int p = 0; p < passes; ++p) {
    const TestRays start = TestRays::Assorted(4000, 10 + (uint32_t)p, 20 + (uint32_t)p, 1.0f, true);
    std::vector<pnt_rng> rngs = start.rngs;
    pnt_ray_batch rays{start.o.data(), start.d.data(), nullptr, nullptr, start.n};
    pnt_simd_tracker st;
    pnt_simd_tracker_init(&st, grid, &m);
    st.mode = PNT_MAJORANT_PROGRESSIVE;
    st.recorder = rec;
    std::vector<float> out(start.n);
    EXPECT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RESIDUAL_RATIO, &rays,
                                              rngs.data(), out.data()), PNT_OK);
    EXPECT_EQ(pnt_grid_end_pass(grid, &rec, 1, nullptr), PNT_OK);
  }
  pnt_recorder_destroy(rec);
  return grid;
}

// The optical depth of the medium (density x scale) clamped into [floor,
// majorant] of each segment of the grid: what a residual pass over the
// learned control estimates. clamp(mu, f, m) = min(mu, m) + f - min(mu, f)
// for f <= m, so two capped integrals per segment. `with_floor` false: the
// majorant clamp alone (the negative control's reference).
double ResidualClampedDepth(const pnt_medium &m, float scale, const pnt_grid *grid,
                            const float o[3], const float d[3], bool with_floor) {
  pnt_segment_iterator it;
  EXPECT_EQ(pnt_segment_iterator_init(&it, grid, o, d, 0.0f, INFINITY), PNT_OK);
  const float *floors = pnt_grid_floors(grid);
  double tau = 0;
  pnt_segment seg;
  while (pnt_segment_iterator_next(&it, &seg)) {
    double upper = 0, lower = 0;
    const double cap = (double)seg.majorant / scale, f = (double)floors[seg.cell] / scale;
    EXPECT_EQ(pnt_medium_clamped_depth(&m, o, d, seg.t0, seg.t1, cap, &upper, nullptr), PNT_OK);
    tau += scale * upper;
    if (!with_floor) continue;
    EXPECT_EQ(pnt_medium_clamped_depth(&m, o, d, seg.t0, seg.t1, f, &lower, nullptr), PNT_OK);
    tau += scale * (f * (double)(seg.t1 - seg.t0) - lower);
  }
  return tau;
}

const float kO[3] = {-0.2f, 0.13f, 0.31f};
const float kD[3] = {1.0f, 0.52f, 0.27f};  // crosses the unit box obliquely
// A second ray through the box centre (the core and shell features).
const float kO2[3] = {-0.3f, 0.47f, 0.52f};
const float kD2[3] = {1.0f, -0.02f, 0.03f};

struct Estimate {
  Moments s;
  uint64_t evaluations;
};

Estimate SimdResidual(const pnt_medium &m, float scale, pnt_grid *grid, const float o[3],
                      const float d[3], size_t n, uint64_t seed) {
  pnt_recorder *rec = nullptr;
  EXPECT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
  const TestRays b = TestRays::Copies(n, o, d, seed);
  std::vector<pnt_rng> rngs = b.rngs;
  pnt_ray_batch rays{b.o.data(), b.d.data(), nullptr, nullptr, b.n};
  pnt_simd_tracker st;
  pnt_simd_tracker_init(&st, grid, &m);
  st.mode = PNT_MAJORANT_PROGRESSIVE;
  st.recorder = rec;
  st.density_scale = scale;
  std::vector<float> out(n);
  EXPECT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RESIDUAL_RATIO, &rays,
                                            rngs.data(), out.data()), PNT_OK)
      << pnt_last_error_message();
  pnt_recorder_destroy(rec);  // the measured pass is not merged: the grid stays
  return {Stats(out), st.counts.evaluations};
}

// Every test medium, hard ones included: the SIMD residual estimate over the
// learned control matches exp(-depth of the medium clamped into [floor, m])
// within 4 standard errors, on both rays.
class SimdLearnedControl : public ::testing::TestWithParam<int> {};

TEST_P(SimdLearnedControl, ResidualIsUnbiasedForTheClampedMedium) {
  const TestMedium med((uint32_t)GetParam());
  pnt_grid *grid = LearnedControlGrid(med.m, 3);
  ASSERT_TRUE(pnt_grid_has_control(grid));
  // The SIMD passes have taught the grid: controls > 0, and on the smooth
  // media floors > 0 (the clamp from below is exercised). The hard media's
  // features are far smaller than a cell: every cell holds empty space, so
  // their floors are 0 and only the control is learned.
  int floored = 0, controlled = 0;
  for (uint32_t c = 0; c < pnt_grid_cell_count(grid); ++c) {
    floored += pnt_grid_floors(grid)[c] > 0;
    controlled += pnt_grid_controls(grid)[c] > 0;
  }
  EXPECT_GT(controlled, 0) << med.name;
  if (GetParam() < PNT_MEDIUM_STANDARD_COUNT) {
    EXPECT_GT(floored, 0) << med.name;
  }
  for (int ray = 0; ray < 2; ++ray) {
    const float *o = ray ? kO2 : kO, *d = ray ? kD2 : kD;
    const double T = std::exp(-ResidualClampedDepth(med.m, 1.0f, grid, o, d, true));
    const Estimate e = SimdResidual(med.m, 1.0f, grid, o, d, 20000, 41 + (uint64_t)ray);
    EXPECT_LT(std::fabs(e.s.mean - T), 4 * e.s.se + 1e-6)
        << med.name << " ray " << ray << ": mean " << e.s.mean << " T " << T << " se " << e.s.se;

    EXPECT_GT(e.evaluations, 0u);
  }
  pnt_grid_destroy(grid);
}

INSTANTIATE_TEST_SUITE_P(EveryTestMedium, SimdLearnedControl,
                         ::testing::Range(0, (int)kMediumCount));

// After learning (24 SIMD passes over the oracle majorants) the floors have
// come down below the density where these rays look (each undershoot
// lowers its floor), so the estimate is unbiased for the medium itself:
// within 4 standard errors of the exact transmittance on every test medium.
// (After 3 passes the Gaussians' and voxels' floors still clip the central
// ray by 5 %, beyond 4 SE: the transient bias of the method, exact for its grid.)
TEST_P(SimdLearnedControl, ResidualIsUnbiasedForTheMediumAfterLearning) {
  const TestMedium med((uint32_t)GetParam());
  pnt_grid *grid = LearnedControlGrid(med.m, 24);
  for (int ray = 0; ray < 2; ++ray) {
    const float *o = ray ? kO2 : kO, *d = ray ? kD2 : kD;
    double tau = 0;
    ASSERT_EQ(pnt_medium_optical_depth(&med.m, o, d, 0.0, INFINITY, &tau, nullptr), PNT_OK);
    const Estimate e = SimdResidual(med.m, 1.0f, grid, o, d, 20000, 61 + (uint64_t)ray);
    EXPECT_LT(std::fabs(e.s.mean - std::exp(-tau)), 4 * e.s.se + 1e-6)
        << med.name << " ray " << ray << ": mean " << e.s.mean << " exact " << std::exp(-tau)
        << " se " << e.s.se;
  }
  pnt_grid_destroy(grid);
}

// Negative control: the grid learned on a medium, then tracked over the
// same medium at 0.3x its density, so the floors lie ABOVE the density: the
// residual clamp raises it (biased for the true medium, exact for the
// clamped one). The test's reference must see that: the estimate matches
// the floor-clamped depth and is many standard errors away from the
// majorant-clamped depth (what a tracker that ignored the floor would be
// compared with).
TEST(SimdLearnedControl, NegativeControlFloorsAboveTheDensityAreDetected) {
  for (uint32_t index : {0u, 1u}) {  // constant, ramp
    const TestMedium med(index);
    pnt_grid *grid = LearnedControlGrid(med.m, 3);
    const float scale = 0.3f;
    const double T_floor = std::exp(-ResidualClampedDepth(med.m, scale, grid, kO, kD, true));
    const double T_plain = std::exp(-ResidualClampedDepth(med.m, scale, grid, kO, kD, false));
    const Estimate e = SimdResidual(med.m, scale, grid, kO, kD, 20000, 5);
    EXPECT_LT(std::fabs(e.s.mean - T_floor), 4 * e.s.se + 1e-6) << med.name;
    EXPECT_GT(std::fabs(e.s.mean - T_plain), 10 * e.s.se)
        << med.name << ": floors above the density must bias the estimate (" << e.s.mean
        << " vs " << T_plain << ")";
    pnt_grid_destroy(grid);
  }
}

// The scalar tracker's rule, lane by lane, on every compiled target: on a
// grid with a learned control the SIMD residual tracker gives nearly every
// ray the scalar tracker's estimate and stream, the same evaluation count,
// means within 3 standard errors of the difference, and the recorder the
// same control statistics (the ratio estimator too: pnt_clamp records them
// on a grid with a control); CLAMPED mode (the floor clamp without records)
// as well.
TEST(SimdLearnedControl, SameAsTheScalarTrackerOnEveryTarget) {
  int tested = 0;
  for (const std::string &target : CompiledTargets()) {
    if (!pnt_simd_force_target(target.c_str())) continue;
    ++tested;
    for (uint32_t index : {4u, 5u, 7u}) {  // voxels, cloud, peaks
      const TestMedium med(index);
      pnt_grid *grid = LearnedControlGrid(med.m, 2);
      const uint32_t cells = pnt_grid_cell_count(grid);
      for (auto [est, mode] : {std::pair{PNT_ESTIMATOR_RESIDUAL_RATIO, PNT_MAJORANT_PROGRESSIVE},
                               std::pair{PNT_ESTIMATOR_RATIO, PNT_MAJORANT_PROGRESSIVE},
                               std::pair{PNT_ESTIMATOR_RESIDUAL_RATIO, PNT_MAJORANT_CLAMPED}}) {
        const bool progressive = mode == PNT_MAJORANT_PROGRESSIVE;
        pnt_recorder *rec_simd = nullptr, *rec_scalar = nullptr;
        ASSERT_EQ(pnt_recorder_create(grid, &rec_simd), PNT_OK);
        ASSERT_EQ(pnt_recorder_create(grid, &rec_scalar), PNT_OK);
        const size_t n = 3000;
        const TestRays start = TestRays::Assorted(n, 1, 0, 1.0f, false);
        std::vector<pnt_rng> rngs = start.rngs;
        pnt_ray_batch rays{start.o.data(), start.d.data(), nullptr, nullptr, n};
        pnt_simd_tracker st;
        pnt_simd_tracker_init(&st, grid, &med.m);
        st.mode = mode;
        st.recorder = progressive ? rec_simd : nullptr;
        std::vector<float> simd(n);
        ASSERT_EQ(pnt_simd_estimate_transmittance(&st, est, &rays, rngs.data(), simd.data()),
                  PNT_OK);
        pnt_tracker tr;
        pnt_tracker_init(&tr, grid, pnt_medium_density_fn, const_cast<pnt_medium *>(&med.m));
        tr.mode = mode;
        tr.recorder = progressive ? rec_scalar : nullptr;
        std::vector<pnt_rng> srngs = start.rngs;
        std::vector<float> scalar(n, 0.0f);
        size_t same = 0, same_rng = 0;
        for (size_t i = 0; i < n; ++i) {
          ASSERT_EQ(pnt_estimate_transmittance(&tr, est, &start.o[3 * i], &start.d[3 * i], 0.0f,
                                               INFINITY, &srngs[i], &scalar[i]), PNT_OK);
          same += std::fabs(simd[i] - scalar[i]) <= 1e-4f * (1.0f + std::fabs(scalar[i]));
          same_rng += srngs[i].counter == rngs[i].counter;
        }
        const std::string what = target + " " + med.name + " " + pnt_estimator_name(est) + " " +
                                 pnt_majorant_mode_name(mode);
        EXPECT_GE(same, n * 97 / 100) << what;
        EXPECT_GE(same_rng, n * 97 / 100) << what;
        const Moments a = Stats(simd), b = Stats(scalar);
        EXPECT_LT(std::fabs(a.mean - b.mean), 3 * std::sqrt(a.se * a.se + b.se * b.se) + 1e-6)
            << what;
        EXPECT_NEAR((double)st.counts.evaluations / (double)tr.counts.evaluations, 1.0, 0.01)
            << what;
        if (!progressive) {  // CLAMPED records nothing
          pnt_recorder_destroy(rec_simd);
          pnt_recorder_destroy(rec_scalar);
          continue;
        }
        // The control statistics: the same cells, counts and minima.
        std::vector<float> min_a(cells, INFINITY), min_b(cells, INFINITY);
        std::vector<double> sum_a(cells, 0.0), sum_b(cells, 0.0);
        std::vector<uint64_t> cnt_a(cells, 0), cnt_b(cells, 0);
        ASSERT_EQ(pnt_recorder_export_control(rec_simd, min_a.data(), sum_a.data(), cnt_a.data(),
                                              cells), PNT_OK);
        ASSERT_EQ(pnt_recorder_export_control(rec_scalar, min_b.data(), sum_b.data(),
                                              cnt_b.data(), cells), PNT_OK);
        uint64_t total_a = 0, total_b = 0;
        for (uint32_t c = 0; c < cells; ++c) {
          total_a += cnt_a[c];
          total_b += cnt_b[c];
        }
        EXPECT_EQ(total_a, st.counts.evaluations - st.counts.invalid) << what;
        EXPECT_NEAR((double)total_a, (double)total_b, 0.01 * (double)total_b + 5) << what;
        pnt_recorder_counts cs;
        pnt_recorder_get_counts(rec_simd, &cs);
        EXPECT_EQ(cs.evaluations, st.counts.evaluations) << what;
        EXPECT_EQ(cs.clamps, st.counts.exceeded) << what;
        pnt_recorder_destroy(rec_simd);
        pnt_recorder_destroy(rec_scalar);
      }
      pnt_grid_destroy(grid);
    }
  }
  pnt_simd_force_target(nullptr);
  EXPECT_GE(tested, 2);
}

// Learning through the SIMD tracker alone: on the ramp, the passes' records
// (excess, undershoot, control statistics) turn a grid with no evidence
// (control 0 = ratio tracking) into one whose control lies inside every
// evaluated cell's density range, and whose residual estimate costs fewer
// evaluations than ratio tracking at a lower variance.
TEST(SimdLearnedControl, ControlLearnedBySimdPassesCutsVariance) {
  const TestMedium med(1u);
  pnt_grid *grid = LearnedControlGrid(med.m, 0);
  const uint32_t cells = pnt_grid_cell_count(grid);
  for (uint32_t c = 0; c < cells; ++c) ASSERT_EQ(pnt_grid_controls(grid)[c], 0.0f);
  pnt_grid_destroy(grid);
  grid = LearnedControlGrid(med.m, 4);
  int positive = 0;
  for (uint32_t c = 0; c < cells; ++c) {
    const float f = pnt_grid_floors(grid)[c], k = pnt_grid_controls(grid)[c];
    const float m = pnt_grid_majorants(grid)[c];
    EXPECT_LE(f, k);
    EXPECT_LE(k, m);
    positive += k > 0.0f;
  }
  EXPECT_GT(positive, (int)cells / 2);
  const Estimate res = SimdResidual(med.m, 1.0f, grid, kO, kD, 20000, 9);
  // Ratio tracking on the same grid and ray.
  pnt_recorder *rec = nullptr;
  ASSERT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
  const TestRays b = TestRays::Copies(20000, kO, kD, 9);
  std::vector<pnt_rng> rngs = b.rngs;
  pnt_ray_batch rays{b.o.data(), b.d.data(), nullptr, nullptr, b.n};
  pnt_simd_tracker st;
  pnt_simd_tracker_init(&st, grid, &med.m);
  st.mode = PNT_MAJORANT_PROGRESSIVE;
  st.recorder = rec;
  std::vector<float> out(b.n);
  ASSERT_EQ(pnt_simd_estimate_transmittance(&st, PNT_ESTIMATOR_RATIO, &rays, rngs.data(),
                                            out.data()), PNT_OK);
  const Moments ratio = Stats(out);
  EXPECT_LT(res.evaluations, st.counts.evaluations);
  EXPECT_LT(res.s.se, ratio.se) << "residual se " << res.s.se << ", ratio se " << ratio.se;
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

}  // namespace
