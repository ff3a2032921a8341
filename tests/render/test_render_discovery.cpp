// SPDX-License-Identifier: Apache-2.0
// Discovery on grids that learn coarse-to-fine (issue 17): its cost follows
// the image, not the cell count, and its paths cover the shadow and bounce
// rays the tracer traces, not only the camera rays.
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace pntr;
using namespace pntr_test;

namespace {

RenderSettings discovery_settings(uint32_t res) {
  RenderSettings rs;
  rs.mode = MajorantMode::Progressive;
  rs.grid_res = res;
  rs.threads = 1;
  rs.seed = 11;
  rs.tracker = TrackerBackend::Scalar;
  return rs;
}

// Discovery evaluations of a 24x24 image of the Gaussian blobs.
uint64_t discovery_cost(uint32_t res, unsigned learning, uint64_t *budget) {
  Scene s = box_scene(24, 24, 0.5f, true);
  s.max_depth = 1;
  RenderSettings rs = discovery_settings(res);
  rs.learning = learning;
  Renderer r;
  if (!setup(r, s, analytic(2, 8.0f, Rgb(0.9f), 0.3f, s), rs)) return 0;
  r.set_image_passes(16);
  std::string err;
  EXPECT_EQ(PNT_OK, r.discover(nullptr)) << pnt_last_error_message();
  *budget = uint64_t(rs.discovery_per_sample * 24 * 24);
  return r.discovery_evaluations();
}

// A scene whose visible blob is shadowed by a denser blob that no camera
// ray reaches: the boundary box is [0,1] x [0,2] x [0,1], the camera sees
// y <= ~1.15 of it, the shadowing blob sits at y = 1.43 on the sun's
// direction from the visible one, 4 times denser.
struct ShadowScene {
  Scene s;
  pnt_medium pm;
  float k = 6.0f;
  float hidden[3];
};

ShadowScene shadow_scene() {
  ShadowScene out;
  out.s = box_scene(64, 64, 0.5f, true);  // 4096 samples: ~4000 evaluations
  out.s.max_depth = 1;
  out.s.boundary.hi = Vec3(1, 2, 1);
  const Vec3 sun = out.s.lights[1].to_light;
  const Vec3 vis(0.5f, 0.45f, 0.6f), hid = vis + sun * 1.1f;
  EXPECT_EQ(pnt_medium_standard(2, &out.pm, nullptr), PNT_OK);
  out.pm.box_min[0] = out.pm.box_min[1] = out.pm.box_min[2] = 0.0f;
  out.pm.box_max[0] = out.pm.box_max[2] = 1.0f;
  out.pm.box_max[1] = 2.0f;
  out.pm.gaussian_count = 2;
  out.pm.gaussians[0] = pnt_gaussian{{vis.x, vis.y, vis.z}, 0.12f, 1.0f};
  out.pm.gaussians[1] = pnt_gaussian{{hid.x, hid.y, hid.z}, 0.10f, 4.0f};
  out.hidden[0] = hid.x, out.hidden[1] = hid.y, out.hidden[2] = hid.z;
  return out;
}

struct ShadowResult {
  float majorant = 0;  // of the hidden blob's centre cell after discovery
  float density = 0;   // the extinction there
  int observed_near = 0;  // observed cells within 1.5 sigma of its centre
  uint64_t evaluations = 0;
};

ShadowResult discover_shadow(bool secondary) {
  ShadowScene sc = shadow_scene();
  std::unique_ptr<Medium> m;
  std::string err;
  ShadowResult out;
  EXPECT_EQ(PNT_OK, Medium::create_analytic(sc.pm, sc.k, Rgb(0.9f), 0.3f, sc.s.boundary, &m)) << pnt_last_error_message();
  if (!m) return out;
  RenderSettings rs = discovery_settings(32);
  rs.discovery_secondary = secondary;
  rs.warmup = false;
  Renderer r;
  if (!setup(r, sc.s, std::move(m), rs)) return out;
  r.set_image_passes(4);
  EXPECT_EQ(PNT_OK, r.discover(nullptr)) << pnt_last_error_message();
  uint32_t cell = 0;
  EXPECT_EQ(pnt_grid_cell_of_point(r.grid(), sc.hidden, &cell), PNT_OK);
  out.majorant = pnt_grid_majorant(r.grid(), cell);
  out.density = sc.k * pnt_medium_density(&sc.pm, sc.hidden);
  for (uint32_t c = 0; c < pnt_grid_cell_count(r.grid()); ++c) {
    float lo[3], hi[3], d2 = 0;
    EXPECT_EQ(pnt_grid_cell_bounds(r.grid(), c, lo, hi), PNT_OK);
    for (int k = 0; k < 3; ++k) {
      const float x = 0.5f * (lo[k] + hi[k]) - sc.hidden[k];
      d2 += x * x;
    }
    if (d2 <= 0.15f * 0.15f && !pnt_grid_cell_unobserved(r.grid(), c)) ++out.observed_near;
  }
  out.evaluations = r.discovery_evaluations();
  return out;
}

}  // namespace

// 16^3 and 128^3 grids (512 times the cells), same image: discovery costs
// the same, within the budget of one evaluation per camera sample. The
// paper's rule keeps its budget per cell and pays for the cells (control).
TEST(RenderDiscovery, BudgetDoesNotGrowWithTheCellCount) {
  uint64_t budget = 0;
  const uint64_t coarse = discovery_cost(16, PNT_LEARN_DEFAULT, &budget);
  const uint64_t fine = discovery_cost(128, PNT_LEARN_DEFAULT, &budget);
  EXPECT_GT(coarse, 0u);
  EXPECT_GT(fine, 0u);
  EXPECT_LE(fine, budget);
  EXPECT_LE(coarse, budget);
  EXPECT_LE(double(fine), 2.0 * double(coarse)) << coarse << " vs " << fine;
}

TEST(RenderDiscovery, PaperRuleBudgetPerCellGrowsWithTheCellCountNegativeControl) {
  uint64_t budget = 0;
  const uint64_t coarse = discovery_cost(16, PNT_LEARN_PAPER, &budget);
  const uint64_t fine = discovery_cost(64, PNT_LEARN_PAPER, &budget);
  EXPECT_GT(double(fine), 3.0 * double(coarse)) << coarse << " vs " << fine;
}

// The shadowing blob is found by the shadow rays of the discovery paths:
// cells of its core are observed, and its centre cell's majorant (own or
// inherited from them) covers most of the density there (the passes learn
// the rest).
TEST(RenderDiscovery, ShadowRaysFindAMediumTheCameraMisses) {
  const ShadowResult with = discover_shadow(true);
  EXPECT_GT(with.observed_near, 0);
  EXPECT_GE(with.majorant, 0.5f * with.density) << with.majorant << " vs " << with.density;
  EXPECT_LE(with.evaluations, uint64_t(64 * 64));  // one evaluation per camera sample
}

// Negative control: camera rays alone never reach the shadowing blob; its
// cells stay unobserved and inherit the visible blob's 4x lower value.
TEST(RenderDiscovery, CameraRaysAloneMissTheShadowingMediumNegativeControl) {
  const ShadowResult camera = discover_shadow(false);
  EXPECT_EQ(camera.observed_near, 0);
  EXPECT_LT(camera.majorant, 0.5f * camera.density) << camera.majorant << " vs " << camera.density;
}

// A budget per sample that is NaN, infinite, 0 or negative is a set-up error.
TEST(RenderDiscovery, BadPerSampleBudgetIsASetupError) {
  for (double bad : {std::nan(""), double(INFINITY), 0.0, -1.0}) {
    Scene s = box_scene(8, 8, 0.5f, true);
    RenderSettings rs = discovery_settings(16);
    rs.discovery_per_sample = bad;
    Renderer r;
    std::string err;
    EXPECT_NE(PNT_OK, r.setup_with_medium(s, analytic(2, 8.0f, Rgb(0.9f), 0.3f, s), rs)) << bad;
    err = pnt_last_error_message();
    EXPECT_NE(err.find("per sample"), std::string::npos) << err;
  }
}

// Beyond 4096 samples the budget grows like their square root: a 320x240
// image discovers within sqrt(4096 x 76800) = 17736 evaluations, a fifth of
// an evaluation per sample (it would be 76800 at one per sample).
TEST(RenderDiscovery, BudgetGrowsLikeTheSquareRootOfLargeImages) {
  Scene s = box_scene(320, 240, 0.5f, true);
  s.max_depth = 1;
  RenderSettings rs = discovery_settings(64);
  Renderer r;
  ASSERT_TRUE(setup(r, s, analytic(2, 8.0f, Rgb(0.9f), 0.3f, s), rs));
  r.set_image_passes(4);
  std::string err;
  ASSERT_EQ(PNT_OK, r.discover(nullptr)) << pnt_last_error_message();
  EXPECT_LE(r.discovery_evaluations(), uint64_t(std::sqrt(4096.0 * 320 * 240)));
  EXPECT_GT(r.discovery_evaluations(), uint64_t(4096));
}
