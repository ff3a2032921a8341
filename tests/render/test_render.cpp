// SPDX-License-Identifier: Apache-2.0
// Image-level checks of pnt-render that would catch a wrong renderer.
#include "image_io.h"
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

using namespace pntr;
using namespace pntr_test;

namespace {

struct AbsorptionResult {
  double z_total = 0;   // z-score of the summed deviation over all pixels
  double z_max = 0;     // largest per-pixel |z|
};

// A purely absorbing medium (albedo 0) in front of a constant environment
// of radiance 1: every pixel must average to the transmittance of its
// centre ray, T = exp(-k * optical depth), from pnt_media's closed form.
AbsorptionResult absorption(MajorantMode mode, float constant, int passes) {
  const int W = 12, H = 12;
  const float k = 2.5f;
  Scene s = box_scene(W, H, 1.0f, false);
  pnt_medium pm;
  auto m = analytic(2, k, Rgb(0.0f), 0.0f, s, &pm);  // Gaussians
  RenderSettings rs;
  rs.mode = mode;
  rs.constant = constant;
  rs.grid_res = 8;
  rs.threads = 1;
  rs.jitter = false;
  rs.seed = 7;
  Renderer r;
  AbsorptionResult out;
  if (!setup(r, s, std::move(m), rs)) return out;
  std::string err;
  for (int p = 0; p < passes; ++p) EXPECT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  std::vector<float> img;
  r.image(&img);
  double dev = 0, var = 0;
  int covered = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      Vec3 o, d;
      r.camera_ray(x, y, 0.5f, 0.5f, &o, &d);
      const float fo[3] = {o.x, o.y, o.z}, fd[3] = {d.x, d.y, d.z};
      double tau = 0;
      EXPECT_EQ(pnt_medium_optical_depth(&pm, fo, fd, 0.0, 100.0, &tau, nullptr), PNT_OK);
      double T = std::exp(-double(k) * tau);
      double mean = img[3 * size_t(y * W + x)];
      EXPECT_EQ(img[3 * size_t(y * W + x)], img[3 * size_t(y * W + x) + 1]);  // grey
      double v = T * (1 - T) / passes;  // binary estimator per pass
      if (v > 0) {
        out.z_max = std::max(out.z_max, std::fabs(mean - T) / std::sqrt(v));
        ++covered;
      } else {
        EXPECT_EQ(mean, T);
      }
      dev += mean - T;
      var += v;
    }
  EXPECT_GT(covered, W * H / 4);  // the medium covers much of the image
  out.z_total = var > 0 ? std::fabs(dev) / std::sqrt(var) : 0;
  return out;
}

}  // namespace

TEST(Render, PureAbsorptionIsTheTransmittance_Oracle) {
  AbsorptionResult a = absorption(MajorantMode::Oracle, 0, 400);
  EXPECT_LT(a.z_total, 4.0);
  EXPECT_LT(a.z_max, 5.5);
}

TEST(Render, PureAbsorptionIsTheTransmittance_BoundingConstant) {
  // The Gaussians' maximum is below 3 (x k = 2.5): 10 bounds everywhere.
  AbsorptionResult a = absorption(MajorantMode::Constant, 10.0f, 400);
  EXPECT_LT(a.z_total, 4.0);
  EXPECT_LT(a.z_max, 5.5);
}

TEST(Render, PureAbsorptionCheckCanFail_FixedTooLowMajorant) {
  // The negative control: a majorant of 0.01 never raised (delta tracking
  // clamps implicitly) is biased, and the same check must see it.
  AbsorptionResult a = absorption(MajorantMode::Fixed, 0, 400);
  EXPECT_GT(a.z_total, 10.0);
}

namespace {
void render_n(Renderer &r, int n) {
  std::string err;
  for (int i = 0; i < n; ++i) ASSERT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
}
// The paper's pass mechanics (no discovery, no warm-up) unless `defaults`.
RenderSettings prog_settings(int threads, float probe_rate = 0.0f, bool skip_first = false,
                             bool defaults = false) {
  RenderSettings rs;
  rs.discovery = defaults;
  rs.warmup = defaults;
  rs.probe_rate = probe_rate;
  rs.skip_first_pass = skip_first;
  rs.mode = MajorantMode::Progressive;
  rs.grid_res = 8;
  rs.threads = threads;
  rs.seed = 99;
  rs.nee = PNT_ESTIMATOR_ADAPTIVE_RATIO;
  return rs;
}
}  // namespace

namespace {
void resume_equals_uninterrupted(float probe_rate, bool skip_first, bool defaults = false) {
  Scene s = box_scene(12, 10, 0.5f, true);
  Renderer a, b, c;
  const RenderSettings rs = prog_settings(1, probe_rate, skip_first, defaults);
  ASSERT_TRUE(setup(a, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  render_n(a, 9);
  ASSERT_TRUE(setup(b, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  render_n(b, 4);
  std::string ck = tmpdir() + "/resume_test" + std::to_string(int(probe_rate)) +
                   (skip_first ? "s" : "") + (defaults ? "d" : "") + ".ckpt", err;
  ASSERT_EQ(PNT_OK, b.save_checkpoint(ck)) << pnt_last_error_message();
  ASSERT_TRUE(setup(c, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  ASSERT_EQ(PNT_OK, c.load_checkpoint(ck)) << pnt_last_error_message();
  EXPECT_EQ(c.passes(), 4u);
  render_n(c, 5);
  std::vector<float> ia, ic;
  a.image(&ia);
  c.image(&ic);
  ASSERT_EQ(ia.size(), ic.size());
  EXPECT_EQ(std::memcmp(ia.data(), ic.data(), ia.size() * sizeof(float)), 0);
  uint32_t n = pnt_grid_cell_count(a.grid());
  EXPECT_EQ(std::memcmp(pnt_grid_majorants(a.grid()), pnt_grid_majorants(c.grid()), n * sizeof(float)), 0);
  EXPECT_EQ(a.total_evaluations(), c.total_evaluations());
  EXPECT_EQ(a.total_probes(), c.total_probes());
  if (probe_rate > 0) EXPECT_GT(a.total_probes(), 0u);
  // A checkpoint of other settings is refused (seed, probe rate, skip), a
  // damaged one too.
  for (int k = 0; k < 5; ++k) {
    Renderer d;
    RenderSettings other = rs;
    if (k == 0) other.seed = 5;
    if (k == 1) other.probe_rate = probe_rate + 0.5f;
    if (k == 2) other.skip_first_pass = !skip_first;
    if (k == 3) other.discovery = !defaults;
    if (k == 4) other.warmup = !defaults;
    ASSERT_TRUE(setup(d, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), other));
    EXPECT_NE(PNT_OK, d.load_checkpoint(ck)) << k;
  }
  FILE *f = std::fopen(ck.c_str(), "r+b");
  ASSERT_NE(f, nullptr);
  std::fseek(f, 100, SEEK_SET);
  std::fputc('X', f);
  std::fclose(f);
  Renderer e;
  ASSERT_TRUE(setup(e, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  EXPECT_NE(PNT_OK, e.load_checkpoint(ck));
  err = pnt_last_error_message();
  EXPECT_NE(err.find("checksum"), std::string::npos) << err;
}
}  // namespace

TEST(Render, ResumeEqualsUninterrupted) { resume_equals_uninterrupted(0.0f, false); }
TEST(Render, ResumeEqualsUninterruptedWithProbesAndSkipFirstPass) {
  resume_equals_uninterrupted(2.0f, true);
}
TEST(Render, ResumeEqualsUninterruptedWithDiscoveryAndWarmup) {
  resume_equals_uninterrupted(0.1f, false, true);
}

// Cancellation was the string "cancelled" in the error text, compared by
// the caller: now a status, PNT_ERROR_CANCELLED, of the discovery rounds
// and of a pass; the cancelled work leaves nothing (the next pass renders
// as if it had never started).
TEST(Render, ACancelledPassOrDiscoveryReturnsPntErrorCancelled) {
  Scene s = box_scene(12, 10, 0.5f, true);
  RenderSettings rs = prog_settings(1, 0.1f, false, true);
  Renderer r, plain;
  ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  ASSERT_TRUE(setup(plain, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  const std::atomic<bool> stop{true};
  EXPECT_EQ(PNT_ERROR_CANCELLED, r.discover(&stop));
  EXPECT_STREQ("cancelled", pnt_last_error_message());
  EXPECT_EQ(0u, r.discovery_rounds());
  EXPECT_EQ(PNT_ERROR_CANCELLED, r.render_pass(nullptr, &stop));
  EXPECT_EQ(0u, r.passes());
  ASSERT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  ASSERT_EQ(PNT_OK, plain.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  ASSERT_EQ(PNT_OK, r.discover(&stop));  // done already: nothing to cancel
  EXPECT_EQ(PNT_ERROR_CANCELLED, r.render_pass(nullptr, &stop));
  EXPECT_EQ(1u, r.passes());
  std::vector<float> a, b;
  r.image(&a);
  plain.image(&b);
  EXPECT_EQ(a, b);
}

TEST(Render, DiscoveryRunsBeforePassOneWithinItsBudgetAndWarmupIsBounded) {
  Scene s = box_scene(12, 10, 0.5f, true);
  Renderer r;
  RenderSettings rs = prog_settings(1, 0.1f, false, true);
  ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
  r.set_image_passes(16);
  std::string err;
  while (r.image_passes() < 16) ASSERT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  EXPECT_GE(r.discovery_rounds(), 1u);
  EXPECT_GT(r.discovery_evaluations(), 0u);
  // round 1 always runs; later ones only within 16 evaluations per cell
  EXPECT_TRUE(r.discovery_rounds() == 1 ||
              double(r.discovery_evaluations()) <= rs.discovery_budget * 8 * 8 * 8);
  EXPECT_LE(r.warmup_passes(), 2u);  // floor(16 / 8)
  EXPECT_EQ(r.passes(), r.image_passes() + r.warmup_passes());
  // the indicator: one value per round and per pass, all in [0, 1]
  ASSERT_EQ(r.indicator_history().size(), r.discovery_rounds() + r.passes());
  EXPECT_DOUBLE_EQ(r.indicator_history()[0], 1.0);  // round 1: all initial
  for (double f : r.indicator_history()) EXPECT_TRUE(f >= 0.0 && f <= 1.0) << f;
  std::vector<float> ip;
  r.aov_initial_path_last(&ip);
  EXPECT_EQ(ip.size(), size_t(12 * 10));
}

TEST(Render, ProbesLeaveTheFirstPassBitIdentical) {
  // Probes are recorded-only evaluations on their own random stream: pass 1
  // (same start grid) must be bit-identical, at a higher evaluation count;
  // on the paper's rule the grid they leave behind is at least as high
  // everywhere (on a learning grid more observations may refine inherited
  // bounds downwards: only the bit-identical first pass holds there).
  for (unsigned learning : {PNT_LEARN_PAPER, PNT_LEARN_DEFAULT}) {
    Scene s = box_scene(12, 10, 0.5f, true);
    Renderer off, on;
    RenderSettings rs_off = prog_settings(1, 0.0f), rs_on = prog_settings(1, 4.0f);
    rs_off.learning = rs_on.learning = learning;
    ASSERT_TRUE(setup(off, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs_off));
    ASSERT_TRUE(setup(on, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs_on));
    render_n(off, 1);
    render_n(on, 1);
    ASSERT_EQ(off.last_pass().size(), on.last_pass().size());
    EXPECT_EQ(std::memcmp(off.last_pass().data(), on.last_pass().data(),
                          off.last_pass().size() * sizeof(float)), 0);
    EXPECT_EQ(off.total_probes(), 0u);
    EXPECT_GT(on.total_probes(), 0u);
    EXPECT_EQ(on.total_evaluations(), off.total_evaluations() + on.total_probes());
    if (learning != PNT_LEARN_PAPER) continue;
    const float *go = pnt_grid_majorants(off.grid()), *gn = pnt_grid_majorants(on.grid());
    uint32_t raised_more = 0;
    for (uint32_t i = 0; i < pnt_grid_cell_count(on.grid()); ++i) {
      EXPECT_GE(gn[i], go[i]) << i;
      raised_more += gn[i] > go[i];
    }
    EXPECT_GT(raised_more, 0u) << "the probes raised no cell";
  }
}

TEST(Render, SkipFirstPassAveragesPassesTwoOn) {
  // The image with skip_first_pass is pass 1 alone after one pass, then the
  // average of passes 2..n (the same double sums, so bit-exact); the passes
  // themselves are those of a render without the option.
  Scene s = box_scene(12, 10, 0.5f, true);
  Renderer plain, skip;
  ASSERT_TRUE(setup(plain, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), prog_settings(1)));
  ASSERT_TRUE(setup(skip, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), prog_settings(1, 0.0f, true)));
  std::vector<double> sum;
  for (int p = 1; p <= 5; ++p) {
    render_n(plain, 1);
    render_n(skip, 1);
    const std::vector<float> &lp = plain.last_pass();
    ASSERT_EQ(std::memcmp(lp.data(), skip.last_pass().data(), lp.size() * sizeof(float)), 0) << p;
    std::vector<float> img;
    skip.image(&img);
    ASSERT_EQ(img.size(), lp.size());
    if (p == 1) {
      EXPECT_EQ(std::memcmp(img.data(), lp.data(), lp.size() * sizeof(float)), 0);
      sum.assign(lp.size(), 0.0);
      continue;
    }
    for (size_t i = 0; i < lp.size(); ++i) sum[i] += double(lp[i]);
    size_t mismatches = 0;
    for (size_t i = 0; i < lp.size(); ++i) mismatches += img[i] != float(sum[i] * (1.0 / double(p - 1)));
    EXPECT_EQ(mismatches, 0u) << p;
  }
}

TEST(Render, ExrReadsBackThroughOpenExr) {
  if (!have_exr()) GTEST_SKIP() << "no OpenEXR in this build";
  Scene s = box_scene(10, 7, 0.5f, true);
  Renderer r;
  ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), prog_settings(1)));
  render_n(r, 3);
  std::vector<float> img, ev, cl;
  r.image(&img);
  r.aov_evaluations(&ev);
  r.aov_clamp_rate_all(&cl);
  std::string path = tmpdir() + "/readback.exr", err;
  ASSERT_EQ(PNT_OK, write_exr(path, 10, 7, img, {{"aov.evaluations", &ev}, {"aov.clamp_rate_all", &cl}})) << pnt_last_error_message();
  int w = 0, h = 0;
  std::vector<float> rgb;
  std::vector<std::vector<float>> extra;
  ASSERT_EQ(PNT_OK, read_exr(path, &w, &h, &rgb, {"aov.evaluations", "aov.clamp_rate_all"}, &extra)) << pnt_last_error_message();
  EXPECT_EQ(w, 10);
  EXPECT_EQ(h, 7);
  EXPECT_EQ(rgb, img);
  EXPECT_EQ(extra[0], ev);
  EXPECT_EQ(extra[1], cl);
  double total = 0;
  for (float v : ev) total += v;
  EXPECT_NEAR(total * 3, double(r.total_evaluations()), 1e-6 * double(r.total_evaluations()) + 1);
  EXPECT_NE(PNT_OK, read_exr(path, &w, &h, &rgb, {"nope"}, &extra));
}

namespace {
// Issue 17, renderer priors: the analytic medium's exact per-cell maxima as
// a prior (--prior) give zero clamps from pass 1 and count as observed; the
// same render without the prior clamps (negative control).
TEST(Render, ExactPriorGivesZeroClampsFromTheFirstPass) {
  Scene s = box_scene(12, 10, 0.5f, true);
  for (int prior = 0; prior < 2; ++prior) {
    Renderer r;
    RenderSettings rs = prog_settings(1, 0.0f);
    rs.grid_res = 16;
    rs.prior = prior != 0;
    ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
    render_n(r, 4);
    if (prior) {
      EXPECT_EQ(r.total_exceeded(), 0u);
      pnt_grid_learning_stats ls;
      pnt_grid_learning_summary(r.grid(), &ls);
      EXPECT_EQ(ls.exact, pnt_grid_cell_count(r.grid()));
    } else {
      EXPECT_GT(r.total_exceeded(), 0u);
    }
  }
}
}  // namespace
