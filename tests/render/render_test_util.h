/* SPDX-License-Identifier: Apache-2.0 */
// render_test_util.h — tiny scenes over pnt_media's analytic media.
#ifndef PNT_RENDER_TEST_UTIL_H
#define PNT_RENDER_TEST_UTIL_H

#include "medium.h"
#include "render.h"
#include "scene.h"

#include <gtest/gtest.h>
#include <pnt/pnt_media.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace pntr_test {

// The folder CTest gives the tests for their files (PNT_TEST_TMPDIR), else
// the working directory.
inline std::string tmpdir() {
  const char *d = std::getenv("PNT_TEST_TMPDIR");
  return d ? d : ".";
}

// A camera looking at the unit box [0,1]^3 (the boundary) from -z, a
// constant environment of radiance env behind, and an optional sun.
inline pntr::Scene box_scene(int w, int h, float env, bool sun) {
  pntr::Scene s;
  pntr::look_at(pntr::Vec3(0.5f, 0.5f, -1.6f), pntr::Vec3(0.5f, 0.5f, 0.5f), pntr::Vec3(0, 1, 0),
                &s.camera_from_world);
  s.fov = 28;
  s.width = w;
  s.height = h;
  s.max_depth = 16;
  pntr::Light e;
  e.type = pntr::LightType::Infinite;
  e.L = pntr::Rgb(env);
  s.lights.push_back(e);
  if (sun) {
    pntr::Light l;
    l.type = pntr::LightType::Distant;
    l.L = pntr::Rgb(3.0f);
    l.to_light = pntr::normalize(pntr::Vec3(0.3f, 1.0f, -0.4f));
    s.lights.push_back(l);
  }
  s.boundary.type = pntr::BoundaryType::Box;
  s.boundary.lo = pntr::Vec3(0, 0, 0);
  s.boundary.hi = pntr::Vec3(1, 1, 1);
  s.boundary.medium = "analytic";
  return s;
}

// The standard medium `index` of pnt_media (2 = Gaussians) with extinction
// density * k.
inline std::unique_ptr<pntr::Medium> analytic(uint32_t index, float k, pntr::Rgb albedo, float g,
                                              const pntr::Scene &s, pnt_medium *pm_out = nullptr) {
  static std::vector<float> voxels(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  pnt_medium pm;
  EXPECT_EQ(pnt_medium_standard(index, &pm, voxels.data()), PNT_OK);
  if (pm_out) *pm_out = pm;
  std::unique_ptr<pntr::Medium> m;
  std::string err;
  EXPECT_EQ(PNT_OK, pntr::Medium::create_analytic(pm, k, albedo, g, s.boundary, &m)) << pnt_last_error_message();
  return m;
}

inline bool setup(pntr::Renderer &r, const pntr::Scene &s, std::unique_ptr<pntr::Medium> m,
                  const pntr::RenderSettings &rs) {
  const bool ok = r.setup_with_medium(s, std::move(m), rs) == PNT_OK;
  EXPECT_TRUE(ok) << pnt_last_error_message();
  return ok;
}

// Tiles of 8x8 pixels: how many tile means (over all passes) differ by more
// than 3 combined standard errors, the errors from the spread of the tile
// mean over the passes (independent in oracle mode: fixed majorants). a and b hold
// `passes` images of w x h values back to back.
inline int TilesApart(const std::vector<float> &a, const std::vector<float> &b, int w, int h,
               int passes) {
  int apart = 0;
  const size_t px = size_t(w) * size_t(h);
  for (int ty = 0; ty + 8 <= h; ty += 8)
    for (int tx = 0; tx + 8 <= w; tx += 8) {
      double sa = 0, sa2 = 0, sb = 0, sb2 = 0;
      for (int p = 0; p < passes; ++p) {
        double ma = 0, mb = 0;
        for (int y = ty; y < ty + 8; ++y)
          for (int x = tx; x < tx + 8; ++x) {
            ma += a[size_t(p) * px + size_t(y * w + x)] / 64.0;
            mb += b[size_t(p) * px + size_t(y * w + x)] / 64.0;
          }
        sa += ma;
        sa2 += ma * ma;
        sb += mb;
        sb2 += mb * mb;
      }
      const double n = passes, ma = sa / n, mb = sb / n;
      const double va = std::max(0.0, sa2 / n - ma * ma) / (n - 1);
      const double vb = std::max(0.0, sb2 / n - mb * mb) / (n - 1);
      apart += std::fabs(ma - mb) > 3 * std::sqrt(va + vb) + 1e-6;
      if (std::getenv("PNT_TEST_VERBOSE"))
        std::printf("tile %d,%d: %.5f vs %.5f, se %.5f\n", tx, ty, ma, mb, std::sqrt(va + vb));
    }
  return apart;
}

}  // namespace pntr_test

#endif
