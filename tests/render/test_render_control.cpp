// SPDX-License-Identifier: Apache-2.0
// pnt-render's --nee residual-ratio over the grid's learned control
// (pnt_grid_enable_control): the progressive render gives its grid a
// control, the pass boundaries learn it (scalar and SIMD path tracers), the
// shadow rays' image agrees with ratio tracking's within 3 standard errors
// per tile (a 50% denser medium must not: the negative control), and a
// resumed checkpoint continues bit for bit, control included.
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace pntr;
using namespace pntr_test;

namespace {

RenderSettings ResidualSettings(TrackerBackend backend) {
  RenderSettings rs;
  rs.mode = MajorantMode::Progressive;
  rs.grid_res = 8;
  rs.threads = 1;
  rs.seed = 23;
  rs.spp = 4;
  rs.tracker = backend;
  rs.nee = PNT_ESTIMATOR_RESIDUAL_RATIO;
  return rs;
}

void RenderPasses(Renderer &r, int n) {
  for (int i = 0; i < n; ++i)
    ASSERT_EQ(r.render_pass(nullptr, nullptr), PNT_OK) << pnt_last_error_message();
}

std::vector<float> Controls(const pnt_grid *g) {
  const float *c = pnt_grid_controls(g);
  return c ? std::vector<float>(c, c + pnt_grid_cell_count(g)) : std::vector<float>();
}

// Each pass's green channel back to back.
std::vector<float> PassImages(const Scene &s, float k, const RenderSettings &rs, int passes) {
  Renderer r;
  EXPECT_TRUE(setup(r, s, analytic(2, k, Rgb(0.3f), 0.3f, s), rs));
  std::vector<float> out;
  for (int p = 0; p < passes; ++p) {
    EXPECT_EQ(r.render_pass(nullptr, nullptr), PNT_OK) << pnt_last_error_message();
    for (size_t i = 0; i < r.last_pass().size(); i += 3) out.push_back(r.last_pass()[i + 1]);
  }
  return out;
}


}  // namespace

// The render gives its grid a control only for progressive residual ratio
// tracking, and the passes of both path tracers teach it.
TEST(RenderControl, ResidualRatioRenderLearnsTheGridsControl) {
  const Scene s = box_scene(16, 12, 0.5f, true);
  for (TrackerBackend backend : {TrackerBackend::Scalar, TrackerBackend::Simd}) {
    Renderer r;
    ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), ResidualSettings(backend)));
    ASSERT_EQ(pnt_grid_has_control(r.grid()), 1) << r.tracker_backend();
    RenderPasses(r, 2);
    const std::vector<float> early = Controls(r.grid());
    RenderPasses(r, 3);
    const std::vector<float> later = Controls(r.grid());
    ASSERT_EQ(early.size(), later.size());
    int changed = 0, positive = 0;
    for (size_t c = 0; c < later.size(); ++c) {
      changed += early[c] != later[c];
      positive += later[c] > 0.0f;
      EXPECT_LE(pnt_grid_floors(r.grid())[c], later[c]);
      EXPECT_LE(later[c], pnt_grid_majorants(r.grid())[c]);
    }
    EXPECT_GT(positive, 0) << r.tracker_backend();
    EXPECT_GT(changed, 0) << r.tracker_backend() << ": the passes must move the control";
  }
  // ratio tracking, and fixed (oracle) grids, keep a grid without one
  RenderSettings ratio = ResidualSettings(TrackerBackend::Simd);
  ratio.nee = PNT_ESTIMATOR_RATIO;
  RenderSettings oracle = ResidualSettings(TrackerBackend::Simd);
  oracle.mode = MajorantMode::Oracle;
  for (const RenderSettings &rs : {ratio, oracle}) {
    Renderer r;
    ASSERT_TRUE(setup(r, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
    EXPECT_EQ(pnt_grid_has_control(r.grid()), 0);
  }
}

// Residual shadow rays over the learned control estimate the same image as
// ratio tracking's, on both path tracers; exact priors make every pass
// unbiased for the medium, so the passes' spread gives the errors.
TEST(RenderControl, ResidualRatioImageAgreesWithRatioPerTile) {
  const Scene s = box_scene(24, 16, 0.5f, true);
  const int passes = 10;
  for (TrackerBackend backend : {TrackerBackend::Scalar, TrackerBackend::Simd}) {
    RenderSettings res = ResidualSettings(backend);
    res.prior = true;
    RenderSettings ratio = res;
    ratio.nee = PNT_ESTIMATOR_RATIO;
    const std::vector<float> a = PassImages(s, 3.0f, res, passes);
    const std::vector<float> b = PassImages(s, 3.0f, ratio, passes);
    EXPECT_EQ(TilesApart(a, b, s.width, s.height, passes), 0);
    // Negative control: the same comparison tells a 50% denser medium apart.
    const std::vector<float> denser = PassImages(s, 4.5f, ratio, passes);
    EXPECT_GT(TilesApart(a, denser, s.width, s.height, passes), 0);
  }
}

// A checkpoint of a residual-ratio render holds the control's evidence (the
// grid's learning state): resuming it gives the uninterrupted render's
// image, majorants, controls and floors, bit for bit, on both path tracers.
TEST(RenderControl, ResumeWithALearnedControlEqualsUninterrupted) {
  const Scene s = box_scene(12, 10, 0.5f, true);
  for (TrackerBackend backend : {TrackerBackend::Scalar, TrackerBackend::Simd}) {
    const RenderSettings rs = ResidualSettings(backend);
    Renderer a, b, c;
    ASSERT_TRUE(setup(a, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
    RenderPasses(a, 8);
    ASSERT_TRUE(setup(b, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
    RenderPasses(b, 4);
    const std::string ck = tmpdir() + "/resume_control_" + b.tracker_backend() + ".ckpt";
    ASSERT_EQ(b.save_checkpoint(ck), PNT_OK) << pnt_last_error_message();
    ASSERT_TRUE(setup(c, s, analytic(2, 3.0f, Rgb(0.9f), 0.3f, s), rs));
    ASSERT_EQ(c.load_checkpoint(ck), PNT_OK) << pnt_last_error_message();
    ASSERT_EQ(pnt_grid_has_control(c.grid()), 1);
    RenderPasses(c, 4);
    std::vector<float> ia, ic;
    a.image(&ia);
    c.image(&ic);
    ASSERT_EQ(ia.size(), ic.size());
    EXPECT_EQ(std::memcmp(ia.data(), ic.data(), ia.size() * sizeof(float)), 0)
        << a.tracker_backend();
    const size_t n = pnt_grid_cell_count(a.grid());
    EXPECT_EQ(std::memcmp(pnt_grid_majorants(a.grid()), pnt_grid_majorants(c.grid()), n * 4), 0);
    EXPECT_EQ(std::memcmp(pnt_grid_controls(a.grid()), pnt_grid_controls(c.grid()), n * 4), 0);
    EXPECT_EQ(std::memcmp(pnt_grid_floors(a.grid()), pnt_grid_floors(c.grid()), n * 4), 0);
    EXPECT_EQ(a.total_evaluations(), c.total_evaluations());
  }
}
