// SPDX-License-Identifier: Apache-2.0
// Residual ratio tracking over the grid's LEARNED control
// (pnt_grid_enable_control): after progressive learning passes, on every
// standard and hard medium, a pass is an exact estimator of the medium
// clamped into [floor, majorant] of its grid (|mean - reference| < 4
// standard errors, the reference by closed form plus quadrature), and, the
// learned bounds holding, of the exact transmittance. Negative control:
// floors forced above the density (through a crafted learning state) make
// the same estimator detectably biased against the exact transmittance.
// Grids without a control keep the old estimator bit for bit.
#include "tracker_test_util.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>

namespace {

// Standard media 0..5, then the hard media 0..2.
constexpr int kMedia = PNT_MEDIUM_STANDARD_COUNT + PNT_MEDIUM_HARD_COUNT;

struct AnyMedium {
  pnt_medium m{};
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_HARD_VOXEL_COUNT);
  explicit AnyMedium(int index) {
    if (index < PNT_MEDIUM_STANDARD_COUNT)
      pnt_medium_standard(uint32_t(index), &m, voxels.data());
    else
      pnt_medium_hard(uint32_t(index - PNT_MEDIUM_STANDARD_COUNT), &m, voxels.data());
  }
  AnyMedium(const AnyMedium &) = delete;
  AnyMedium &operator=(const AnyMedium &) = delete;
};

std::string any_name(int index) {
  if (index < PNT_MEDIUM_STANDARD_COUNT) {
    Medium m{uint32_t(index)};
    return pnt_medium_kind_name(m.m.kind);
  }
  return pnt_medium_hard_name(uint32_t(index - PNT_MEDIUM_STANDARD_COUNT));
}

// Test rays: random chords, and for the hard media half of them aimed
// through a feature (as test_bias.cpp).
std::vector<TestRay> rays_for(const AnyMedium &med, int index, int n, uint64_t seed) {
  if (index < PNT_MEDIUM_STANDARD_COUNT) return make_rays(med.m, n, seed);
  return hard_rays(med.m, uint32_t(index - PNT_MEDIUM_STANDARD_COUNT), n, seed);
}

// exp(-int clamp(mu, floor, m)) along each ray for the grid as it is now:
// clamp(mu, f, m) = min(mu, m) + max(f - mu, 0) because f < m; the first
// part exactly (pnt_medium_grid_clamped_depth), the second by composite
// Gauss-Legendre per segment (0 wherever the floor is below the density).
std::vector<double> residual_clamped_transmittances(const pnt_medium &m, const pnt_grid *g,
                                                    const std::vector<TestRay> &rays) {
  static const double x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
  static const double w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  const float *floors = pnt_grid_floors(g);
  std::vector<double> out;
  for (const auto &r : rays) {
    double tau = 0.0;
    pnt_medium_grid_clamped_depth(&m, g, r.o, r.d, r.t0, r.t1, &tau, nullptr);
    pnt_segment_iterator it;
    pnt_segment_iterator_init(&it, g, r.o, r.d, r.t0, r.t1);
    pnt_segment s;
    while (pnt_segment_iterator_next(&it, &s)) {
      const double f = floors[s.cell];
      if (!(f > 0.0)) continue;
      const int pieces = 64;
      const double h = (double(s.t1) - s.t0) / pieces;
      for (int i = 0; i < pieces; ++i)
        for (int j = 0; j < 3; ++j) {
          const double t = s.t0 + (i + 0.5) * h + 0.5 * h * x[j];
          const float p[3] = {float(r.o[0] + t * r.d[0]), float(r.o[1] + t * r.d[1]),
                              float(r.o[2] + t * r.d[2])};
          const double mu = pnt_medium_density(&m, p);
          if (mu < f) tau += 0.5 * h * w[j] * (f - mu);
        }
    }
    out.push_back(std::exp(-tau));
  }
  return out;
}

// Learning as a renderer does it: one discovery round (4 stratified probes
// per majorant segment of `rays` random chords; probes feed the control's
// statistics too), then `passes` passes of `rays` chords each, residual
// ratio tracking over the learned control in PROGRESSIVE mode (it records
// excess and undershoots), from 0.01 on a res^3 grid with a control.
Grid learned_grid(const pnt_medium &m, uint32_t res, int passes, int rays) {
  Grid g = unit_grid(res, 0.01f, 0.2f);
  if (!g || pnt_grid_enable_control(g.get()) != PNT_OK) return Grid();
  Recorder rec = recorder_of(g.get());
  pnt_tracker tr = make_tracker(g.get(), &m, PNT_MAJORANT_PROGRESSIVE, rec.get());
  for (int round = 0; round < 2; ++round) {
    InputRng ray_rng(uint64_t(round) + 5);
    for (int i = 0; i < rays; ++i) {
      float o[3], d[3];
      random_chord(ray_rng, o, d);
      pnt_rng rng;
      pnt_rng_init(&rng, 20, uint32_t(i), uint32_t(round), 0);
      pnt_tracker_discover(&tr, o, d, 0, 1, 4, &rng, nullptr);
    }
    pnt_recorder *r = rec.get();
    if (pnt_grid_end_pass(g.get(), &r, 1, nullptr) != PNT_OK) return Grid();
  }
  for (int p = 0; p < passes; ++p) {
    InputRng ray_rng(uint64_t(p) * 7919 + 17);
    for (int i = 0; i < rays; ++i) {
      float o[3], d[3];
      random_chord(ray_rng, o, d);
      pnt_rng rng;
      pnt_rng_init(&rng, 21, uint32_t(i), uint32_t(p), 0);
      float x;
      pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RESIDUAL_RATIO, o, d, 0, 1, &rng, &x);
    }
    pnt_recorder *r = rec.get();
    if (pnt_grid_end_pass(g.get(), &r, 1, nullptr) != PNT_OK) return Grid();
  }
  return g;
}

constexpr int kRays = 48;
constexpr int kSamples = 24000;
constexpr int kPasses = 24, kPassRays = 4096;

class LearnedControl : public ::testing::TestWithParam<int> {};

TEST_P(LearnedControl, ResidualRatioIsExactForItsGridAndUnbiasedAfterLearning) {
  AnyMedium med(GetParam());
  Grid g = learned_grid(med.m, 16, kPasses, kPassRays);
  ASSERT_TRUE(g);
  auto rays = rays_for(med, GetParam(), kRays, 1300 + GetParam());
  auto T = transmittances(rays);
  auto Tr = residual_clamped_transmittances(med.m, g.get(), rays);
  double gap = 0.0;  // how far the learned bounds are from bounding, on these rays
  for (size_t k = 0; k < rays.size(); ++k) gap += std::fabs(Tr[k] - T[k]) / double(rays.size());
  uint32_t cells_with_control = 0;
  for (uint32_t c = 0; c < pnt_grid_cell_count(g.get()); ++c)
    cells_with_control += pnt_grid_controls(g.get())[c] > 0.0f;
  Recorder rec = recorder_of(g.get());
  for (auto mode : {PNT_MAJORANT_CLAMPED, PNT_MAJORANT_PROGRESSIVE}) {
    pnt_tracker tr = make_tracker(g.get(), &med.m, mode, rec.get());
    RunResult exact = run_transmittance(tr, PNT_ESTIMATOR_RESIDUAL_RATIO, rays, Tr, kSamples,
                                        1400 + mode);
    RunResult truth = run_transmittance(tr, PNT_ESTIMATOR_RESIDUAL_RATIO, rays, T, kSamples,
                                        1400 + mode);
    std::printf("%s %s: %u cells with a control; mean(x - T_clamped) %.2e +- %.1e, "
                "mean(x - T) %.2e +- %.1e, mean |T_clamped - T| %.1e, %.1f evaluations\n",
                any_name(GetParam()).c_str(), pnt_majorant_mode_name(mode), cells_with_control,
                exact.d.mean, exact.d.stderr_(), truth.d.mean, truth.d.stderr_(), gap,
                exact.evals_per_call);
    EXPECT_LT(std::fabs(exact.d.mean), 4.0 * exact.d.stderr_() + 1e-9)
        << any_name(GetParam()) << " " << pnt_majorant_mode_name(mode)
        << ": a pass is not exact for its clamped medium";
    EXPECT_LT(std::fabs(truth.d.mean), 4.0 * truth.d.stderr_() + 1e-9)
        << any_name(GetParam()) << " " << pnt_majorant_mode_name(mode)
        << ": biased against the exact transmittance after learning";
  }
  EXPECT_GT(cells_with_control, 0u);
}

// The negative control: floors forced far above the density (every
// majorant doubled, and every evaluated cell's lowest density set to that
// through a crafted learning state, so floor = 2 majorant - delta):
// clamped into [floor, m], the same test against the exact transmittance
// fails.
TEST_P(LearnedControl, FloorsAboveTheDensityAreDetectablyBiased) {
  AnyMedium med(GetParam());
  Grid g = learned_grid(med.m, 16, 8, 2048);
  ASSERT_TRUE(g);
  const uint32_t n = pnt_grid_cell_count(g.get());
  const uint64_t size = pnt_grid_learning_state_size(g.get());
  ASSERT_EQ(size, 16u + 20u * n);  // header + control part (the grid does not learn)
  std::vector<unsigned char> state(size);
  ASSERT_EQ(pnt_grid_save_learning_state(g.get(), state.data(), size, nullptr), PNT_OK);
  // twice the majorants (still bounding), so that even a constant density
  // lies below the forced floor 2m - delta
  std::vector<float> doubled(pnt_grid_majorants(g.get()), pnt_grid_majorants(g.get()) + n);
  for (float &v : doubled) v *= 2.0f;
  ASSERT_EQ(pnt_grid_set_majorants(g.get(), doubled.data(), n), PNT_OK);
  for (uint32_t c = 0; c < n; ++c) {
    uint64_t count;
    std::memcpy(&count, state.data() + 16 + 4 * size_t(n) + 8 * size_t(c), 8);
    const float high = pnt_grid_majorant(g.get(), c);
    if (count) std::memcpy(state.data() + 16 + 4 * size_t(c), &high, 4);
  }
  ASSERT_EQ(pnt_grid_load_learning_state(g.get(), state.data(), size), PNT_OK);
  auto rays = rays_for(med, GetParam(), kRays, 1500 + GetParam());
  auto T = transmittances(rays);
  auto Tr = residual_clamped_transmittances(med.m, g.get(), rays);
  pnt_tracker tr = make_tracker(g.get(), &med.m, PNT_MAJORANT_CLAMPED);
  RunResult truth = run_transmittance(tr, PNT_ESTIMATOR_RESIDUAL_RATIO, rays, T, kSamples, 1600);
  double expected = 0.0;  // what it estimates instead: the forced floors' medium
  for (size_t k = 0; k < rays.size(); ++k) expected += (Tr[k] - T[k]) / double(rays.size());
  // (Its exactness for that medium is the test above; here the estimator is
  // nearly deterministic, with rare events in the cells still unobserved,
  // so a standard error from the sample would not be a fair tolerance.)
  std::printf("%s forced floors: mean(x - T) %.2e +- %.1e, T_clamped - T %.2e\n",
              any_name(GetParam()).c_str(), truth.d.mean, truth.d.stderr_(), expected);
  EXPECT_LT(truth.d.mean, -4.0 * truth.d.stderr_())
      << any_name(GetParam()) << ": floors above the density must darken the estimate";
}

std::string param_name(const ::testing::TestParamInfo<int> &info) { return any_name(info.param); }

INSTANTIATE_TEST_SUITE_P(AllMedia, LearnedControl, ::testing::Range(0, kMedia), param_name);

// A grid without a control: residual ratio tracking with control NULL is
// the old estimator (c = m/2), bit for bit; a control callback on a grid
// WITH a control is used as before (the caller's control wins).
float half_majorant(void *, const pnt_segment *s) { return 0.5f * s->majorant; }

TEST(LearnedControlApi, GridsWithoutAControlKeepTheOldEstimatorBitForBit) {
  Medium med(PNT_MEDIUM_GAUSSIANS);
  Grid plain = bounding_grid(med.m, 8);
  Grid with = bounding_grid(med.m, 8);
  ASSERT_EQ(pnt_grid_enable_control(with.get()), PNT_OK);
  // give `with` a learned control that differs from m/2
  {
    Recorder rec = recorder_of(with.get());
    pnt_tracker tr = make_tracker(with.get(), &med.m, PNT_MAJORANT_PROGRESSIVE, rec.get());
    auto rays = make_rays(med.m, 256, 3);
    for (size_t i = 0; i < rays.size(); ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, 1, uint32_t(i), 0, 0);
      float x;
      pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RESIDUAL_RATIO, rays[i].o, rays[i].d, 0, 1,
                                 &rng, &x);
    }
    pnt_recorder *r = rec.get();
    ASSERT_EQ(pnt_grid_end_pass(with.get(), &r, 1, nullptr), PNT_OK);
  }
  ASSERT_EQ(std::memcmp(pnt_grid_majorants(plain.get()), pnt_grid_majorants(with.get()),
                        4 * pnt_grid_cell_count(plain.get())),
            0);
  auto rays = make_rays(med.m, 64, 4);
  pnt_tracker a = make_tracker(plain.get(), &med.m, PNT_MAJORANT_CLAMPED);
  pnt_tracker b = make_tracker(plain.get(), &med.m, PNT_MAJORANT_CLAMPED);
  b.control = half_majorant;
  pnt_tracker c = make_tracker(with.get(), &med.m, PNT_MAJORANT_CLAMPED);
  c.control = half_majorant;
  pnt_tracker d = make_tracker(with.get(), &med.m, PNT_MAJORANT_CLAMPED);
  int differs = 0;
  for (int i = 0; i < 2000; ++i) {
    const TestRay &r = rays[size_t(i) % rays.size()];
    float x[4];
    pnt_tracker *t[4] = {&a, &b, &c, &d};
    for (int k = 0; k < 4; ++k) {
      pnt_rng rng;
      pnt_rng_init(&rng, 7, uint32_t(i), 0, 0);
      ASSERT_EQ(pnt_estimate_transmittance(t[k], PNT_ESTIMATOR_RESIDUAL_RATIO, r.o, r.d, 0, 1,
                                           &rng, &x[k]),
                PNT_OK);
    }
    ASSERT_EQ(std::memcmp(&x[0], &x[1], 4), 0) << i;
    ASSERT_EQ(std::memcmp(&x[0], &x[2], 4), 0) << i;
    differs += std::memcmp(&x[0], &x[3], 4) != 0;
  }
  EXPECT_EQ(a.counts.evaluations, b.counts.evaluations);
  EXPECT_EQ(a.counts.evaluations, c.counts.evaluations);
  EXPECT_GT(differs, 1000) << "the learned control must be used when no callback is given";
}

}  // namespace
