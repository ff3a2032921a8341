// SPDX-License-Identifier: Apache-2.0
// pnt_bias_scan: bias of pnt-render's learning against an independent
// reference, per grid resolution (issue 17). Not a test: a measuring tool.
//
// Scene: box_scene (render_test_util.h), W x H, the standard Gaussian blobs
// of pnt_media (index 2, closed-form maxima) with extinction x K, single
// scattering (max depth 1), sun + environment. It renders P passes and
// prints, against a reference file (tile means and their standard errors,
// 8x8 tiles, written by --write-ref), the whole-image z (difference over the
// combined standard error), the share of tiles within 3 SE, the worst tile z
// and density evaluations per sample (discovery and warm-up included).
// Standard errors come from the spread of the passes in the image.
//
// Usage: pnt_bias_scan [--res N] [--passes P] [--seed S] [--size W]
//   [--learning full|noreinfer|coarse|observe|paper] [--paper] [--oracle]
//   [--tighten N] [--no-discovery] [--no-warmup]
//   [--discovery-budget B (per cell, paper/observe rules)]
//   [--discovery-per-sample E (coarse-to-fine)] [--camera-only] [--prior] [--ref FILE | --write-ref FILE] [--threads T]
//
// The table of docs/render.md ("Learning on fine grids"), from the build
// folder:
//   B=tests/render/pnt_bias_scan
//   $B --oracle --res 16 --passes 2048 --seed 1000 --write-ref ref.txt
//   for res in 16 64 128 256; do for p in 16 64; do
//     for a in "--learning paper" "" "--no-discovery" "--paper"; do
//       $B --res $res --passes $p --seed 1 $a --ref ref.txt; done; done; done
#include "render_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace pntr;
using namespace pntr_test;

int main(int argc, char **argv) {
  int res = 16, passes = 16, size = 64, threads = 2;
  uint64_t seed = 1;
  unsigned learning = RenderSettings().learning, tighten = 64;
  bool paper = false, oracle = false, discovery = true, warmup = true, prior = false;
  float k = 8.0f;
  double budget = -1, per_sample = -1;
  bool camera_only = false;
  std::string ref, write_ref;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--res") res = std::atoi(v), ++i;
    else if (a == "--passes") passes = std::atoi(v), ++i;
    else if (a == "--seed") seed = std::strtoull(v, nullptr, 10), ++i;
    else if (a == "--size") size = std::atoi(v), ++i;
    else if (a == "--threads") threads = std::atoi(v), ++i;
    else if (a == "--k") k = float(std::atof(v)), ++i;
    else if (a == "--tighten") tighten = unsigned(std::atoi(v)), ++i;
    else if (a == "--ref") ref = v, ++i;
    else if (a == "--write-ref") write_ref = v, ++i;
    else if (a == "--paper") paper = true;
    else if (a == "--oracle") oracle = true;
    else if (a == "--prior") prior = true;
    else if (a == "--no-discovery") discovery = false;
    else if (a == "--no-warmup") warmup = false;
    else if (a == "--discovery-budget") budget = std::atof(v), ++i;
    else if (a == "--discovery-per-sample") per_sample = std::atof(v), ++i;
    else if (a == "--camera-only") camera_only = true;
    else if (a == "--learning") {
      const std::string m = v;
      ++i;
      learning = m == "paper" ? PNT_LEARN_PAPER
                 : m == "observe" ? PNT_LEARN_OBSERVE
                 : m == "coarse" ? (PNT_LEARN_OBSERVE | PNT_LEARN_COARSE_TO_FINE)
                 : m == "noreinfer" ? PNT_LEARN_DEFAULT
                                 : RenderSettings().learning;
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  const int W = size, H = size, TS = 8, NT = (W / TS) * (H / TS);
  Scene s = box_scene(W, H, 0.5f, true);
  s.max_depth = 1;
  auto m = analytic(2, k, Rgb(0.9f, 0.8f, 0.7f), 0.3f, s);
  RenderSettings rs;
  rs.mode = oracle ? MajorantMode::Oracle : MajorantMode::Progressive;
  rs.grid_res = res;
  rs.threads = threads;
  rs.seed = seed;
  rs.learning = learning;
  rs.tighten_evaluations = tighten;
  rs.discovery = discovery;
  rs.prior = prior;
  rs.warmup = warmup;
  if (budget >= 0) rs.discovery_budget = budget;
  if (per_sample >= 0) rs.discovery_per_sample = per_sample;
  rs.discovery_secondary = !camera_only;
  if (paper) {
    rs.discovery = rs.warmup = false;
    rs.probe_rate = 0.0f;
    rs.learning = PNT_LEARN_PAPER;
  }
  Renderer r;
  if (r.setup_with_medium(s, std::move(m), rs) != PNT_OK) {
    std::fprintf(stderr, "setup: %s\n", pnt_last_error_message());
    return 1;
  }
  r.set_image_passes(uint64_t(passes));
  auto tiles = [&](const std::vector<float> &img) {
    std::vector<double> t(size_t(NT + 1), 0.0);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float *p = &img[3 * size_t(y * W + x)];
        const double v = (p[0] + p[1] + p[2]) / 3.0;
        t[size_t((y / TS) * (W / TS) + x / TS)] += v / (TS * TS);
        t[size_t(NT)] += v / (W * H);
      }
    return t;
  };
  std::vector<double> sum(size_t(NT + 1), 0.0), sum2(size_t(NT + 1), 0.0);
  uint64_t entered = 0;
  while (entered < uint64_t(passes)) {
    PassReport rep;
    if (r.render_pass(&rep, nullptr) != PNT_OK) {
      std::fprintf(stderr, "pass: %s\n", pnt_last_error_message());
      return 1;
    }
    if (rep.weight > 0) {
      const std::vector<double> t = tiles(r.last_pass());
      for (int i = 0; i <= NT; ++i) {
        sum[size_t(i)] += t[size_t(i)];
        sum2[size_t(i)] += t[size_t(i)] * t[size_t(i)];
      }
      ++entered;
    }
  }
  std::vector<float> img;
  r.image(&img);
  const std::vector<double> mean = tiles(img);
  std::vector<double> se(size_t(NT + 1));
  const double n = double(entered);
  for (int i = 0; i <= NT; ++i) {
    const double mu = sum[size_t(i)] / n;
    se[size_t(i)] = std::sqrt(std::max(0.0, sum2[size_t(i)] / n - mu * mu) / (n - 1.0));
  }
  const double samples = double(W) * H * double(r.passes());
  const double eps = double(r.total_evaluations()) / samples;
  const double eps_pass =
      double(r.total_evaluations() - r.discovery_evaluations()) / samples;
  pnt_grid_learning_stats ls;
  pnt_grid_learning_summary(r.grid(), &ls);
  if (!write_ref.empty()) {
    FILE *f = std::fopen(write_ref.c_str(), "w");
    if (!f) return 1;
    for (int i = 0; i <= NT; ++i) std::fprintf(f, "%.9g %.9g\n", mean[size_t(i)], se[size_t(i)]);
    std::fclose(f);
    std::printf("reference written: image %.6f +- %.6f, %.1f evals/sample\n", mean[size_t(NT)],
                se[size_t(NT)], eps);
    return 0;
  }
  std::vector<double> rm(size_t(NT + 1)), rse(size_t(NT + 1));
  FILE *f = std::fopen(ref.c_str(), "r");
  if (!f) {
    std::fprintf(stderr, "need --ref FILE\n");
    return 2;
  }
  for (int i = 0; i <= NT; ++i)
    if (std::fscanf(f, "%lf %lf", &rm[size_t(i)], &rse[size_t(i)]) != 2) return 2;
  std::fclose(f);
  int within = 0;
  double worst = 0;
  for (int i = 0; i < NT; ++i) {
    const double z = (mean[size_t(i)] - rm[size_t(i)]) /
                     std::sqrt(se[size_t(i)] * se[size_t(i)] + rse[size_t(i)] * rse[size_t(i)]);
    within += std::fabs(z) <= 3.0;
    if (std::fabs(z) > std::fabs(worst)) worst = z;
  }
  const double zi = (mean[size_t(NT)] - rm[size_t(NT)]) /
                    std::sqrt(se[size_t(NT)] * se[size_t(NT)] + rse[size_t(NT)] * rse[size_t(NT)]);
  std::printf("res %d passes %d: image z %+.2f (%+.3f%%), tiles within 3 SE %.0f%%, worst tile "
              "%+.2f, clamps %llu, evals/sample %.2f (passes alone %.2f; discovery %llu, rounds %u, warm-up passes %llu), observed cells "
              "%u/%u\n",
              res, passes, zi, 100.0 * (mean[size_t(NT)] / rm[size_t(NT)] - 1.0),
              100.0 * within / NT, worst, (unsigned long long)r.total_exceeded(), eps, eps_pass,
              (unsigned long long)r.discovery_evaluations(), r.discovery_rounds(),
              (unsigned long long)r.warmup_passes(), ls.observed,
              pnt_grid_cell_count(r.grid()));
  std::printf("  indicator (rounds, then passes):");
  const std::vector<double> &ind = r.indicator_history();
  for (size_t i = 0; i < ind.size() && i < 14; ++i) std::printf(" %.3f", ind[i]);
  std::printf("\n");
  return 0;
}
