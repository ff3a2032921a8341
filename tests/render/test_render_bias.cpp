// SPDX-License-Identifier: Apache-2.0
// pnt-render with its defaults (discovery before pass 1, the warm-up rule,
// probes 0.1) on a dense-grid scene is within 3 standard errors of its own
// oracle-mode render (independent seeds) at 64 and 1024 passes, over the
// image and in every 8x8 tile; the paper's method (--paper) is not at 64
// passes (negative control). A slow statistical test: nosan.
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace pntr;
using namespace pntr_test;

namespace {

const int W = 16, H = 16, TS = 8, NT = (W / TS) * (H / TS);

// Tile means of the IMAGE (the renderer's weighted average) at each
// checkpoint, and their standard errors from the spread of the passes that
// entered it.
struct Check {
  std::vector<double> mean, se;  // NT tiles, then the whole image
};

std::vector<double> tiles_of(const std::vector<float> &img) {
  std::vector<double> t(NT + 1, 0.0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float *p = &img[3 * size_t(y * W + x)];
      const double v = (p[0] + p[1] + p[2]) / 3.0;
      t[size_t((y / TS) * (W / TS) + x / TS)] += v / (TS * TS);
      t[NT] += v / (W * H);
    }
  return t;
}

std::vector<Check> render(MajorantMode mode, bool defaults, uint64_t seed,
                          const std::vector<uint64_t> &at) {
  Scene s = box_scene(W, H, 0.5f, true);
  auto m = analytic(4, 2.0f, Rgb(0.9f, 0.8f, 0.7f), 0.3f, s);  // dense voxels, max ~12
  RenderSettings rs;
  rs.mode = mode;
  rs.threads = 2;
  rs.seed = seed;
  if (!defaults) {
    rs.discovery = rs.warmup = false;
    rs.probe_rate = 0.0f;
    rs.learning = PNT_LEARN_PAPER;  // the paper's rule (pnt_grid.h)
  }
  Renderer r;
  std::vector<Check> out;
  if (!setup(r, s, std::move(m), rs)) return out;
  r.set_image_passes(at.front());
  std::vector<double> sum(NT + 1, 0.0), sum2(NT + 1, 0.0);
  std::string err;
  for (size_t c = 0; c < at.size();) {
    PassReport rep;
    EXPECT_EQ(PNT_OK, r.render_pass(&rep, nullptr)) << pnt_last_error_message();
    if (rep.weight > 0) {
      std::vector<double> t = tiles_of(r.last_pass());
      for (int i = 0; i <= NT; ++i) { sum[i] += t[i]; sum2[i] += t[i] * t[i]; }
    }
    if (r.image_passes() == at[c] && rep.weight > 0) {
      std::vector<float> img;
      r.image(&img);
      Check k;
      k.mean = tiles_of(img);
      const double n = double(at[c]);
      for (int i = 0; i <= NT; ++i) {
        const double mu = sum[i] / n;
        k.se.push_back(std::sqrt(std::max(0.0, sum2[i] / n - mu * mu) / (n - 1.0)));
      }
      out.push_back(k);
      ++c;
    }
  }
  return out;
}

// The largest |a - b| over tiles and the image, in combined standard errors.
double worst(const Check &a, const Check &b, double *image_z) {
  double w = 0;
  for (int i = 0; i <= NT; ++i) {
    const double z = (a.mean[i] - b.mean[i]) / std::hypot(a.se[i], b.se[i]);
    if (i == NT) *image_z = z;
    w = std::max(w, std::fabs(z));
  }
  return w;
}

}  // namespace

TEST(RenderBias, DefaultsMatchOracleAt64And1024PassesThePapersMethodDoesNot) {
  const std::vector<uint64_t> at = {64, 1024};
  std::vector<Check> oracle = render(MajorantMode::Oracle, true, 21, at);
  std::vector<Check> def = render(MajorantMode::Progressive, true, 22, at);
  std::vector<Check> paper = render(MajorantMode::Progressive, false, 23, {64});
  ASSERT_EQ(oracle.size(), 2u);
  ASSERT_EQ(def.size(), 2u);
  ASSERT_EQ(paper.size(), 1u);
  for (size_t k = 0; k < at.size(); ++k) {
    double z = 0;
    const double w = worst(def[k], oracle[k], &z);
    std::printf("defaults vs oracle, %4llu passes: image %+.2f SE, worst of image and %d tiles "
                "%.2f SE\n", (unsigned long long)at[k], z, NT, w);
    EXPECT_LT(w, 3.0) << at[k] << " passes";
  }
  double z = 0;
  const double w = worst(paper[0], oracle[0], &z);
  std::printf("paper's method vs oracle, 64 passes: image %+.2f SE, worst %.2f SE\n", z, w);
  EXPECT_GT(w, 3.0) << "negative control: the paper's method passes at 64 passes";
}
