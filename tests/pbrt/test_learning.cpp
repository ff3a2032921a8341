// SPDX-License-Identifier: Apache-2.0
// The learning phase of the pbrt adapter (learning.hpp, Registry::BeginWave):
// a stand-in for pbrt-v4's ImageTileIntegrator wave loop, with the patch's
// calls in the same places, over a ratio-tracking "SampleT_maj" through a
// medium with a thin dense slab. Checks: discovery rounds run and stop by the
// schedule's rule, warm-up and discovery waves are dropped and never use the
// image's sample indices, the image gets exactly spp samples per pixel, the
// off switch restores the old behaviour, results do not depend on the thread
// count, and the learned image is right where the paper's method is not.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <algorithm>
#include <vector>

using pnt_test::Bounds;
using pnt_test::Params;
using pnt_test::Spec;
using pnt_test::Spectrum4;
using pnt_test::StockHomogeneousIterator;
using pnt_test::XYZ;

namespace {

using It = pnt::pbrt::ProgressiveIterator<StockHomogeneousIterator, 4>;

struct Props {
  Spectrum4 sigma_a, sigma_s;
};

// Density: a slab of 30 at x in [0.40, 0.45) (optical depth 1.5), 0.2 elsewhere.
float Density(float x) { return x >= 0.40f && x < 0.45f ? 30.f : 0.2f; }
const double kExactT = std::exp(-(30.0 * 0.05 + 0.2 * 0.95));

uint64_t Hash(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Render {
  int pixels = 64, spp = 64, threads = 1;
  bool learning = true, begin_wave = true;
  int res = 16;
  float share = 1.f;  // "majorantdiscoveryshare"
  // results
  std::vector<double> film;        // per pixel: sum of estimates
  std::vector<int> film_samples;   // per pixel
  int max_image_index = -1, min_learning_index = 1 << 30, waves = 0;
  std::vector<pnt::WaveKind> kinds;
  std::vector<uint64_t> probes;    // per pass
  std::vector<float> grid;

  double Sample(const pnt::pbrt::MediumMajorants &mm, int pixel, int index) {
    const Spectrum4 sigma_t = Spec(1.f, 1.f, 1.f, 1.f);
    const float y = (float(pixel) + 0.5f) / float(pixels);
    It it(StockHomogeneousIterator(0.f, 1.f, sigma_t), mm, XYZ{0, y, 0.5f},
          XYZ{1, 0, 0}, 0.f, 1.f, sigma_t);
    uint64_t rng = Hash(uint64_t(pixel) * 1000003u + uint64_t(index));
    double T = 1.0;
    while (auto s = it.Next()) {
      auto props = [&](float t) {
        Props p;
        for (int i = 0; i < 4; ++i) p.sigma_a[i] = 0.f, p.sigma_s[i] = Density(t);
        return p;
      };
      pnt::pbrt::Probe(it, *s, props);
      const float maj = s->sigma_maj[0];
      float t = s->tMin;
      while (maj > 0.f) {  // ratio tracking with the segment's majorant
        rng = Hash(rng);
        t -= std::log(1.f - float(rng >> 40) * (1.f / 16777216.f)) / maj;
        if (t >= s->tMax) break;
        Props p = props(t);
        pnt::pbrt::ClampAndRecord(it, p.sigma_a, p.sigma_s, s->sigma_maj);
        T *= 1.0 - double(p.sigma_a[0] + p.sigma_s[0]) / maj;
      }
    }
    return T;
  }

  void Run() {
    pnt::Registry registry;
    Params params;
    params.bools["progressive"] = true;
    params.ints["majorantres"] = {res};
    if (!learning) params.bools["majorantlearning"] = false;
    if (share != 1.f) params.floats["majorantdiscoveryshare"] = share;
    pnt::pbrt::MediumMajorants mm;
    ASSERT_EQ(mm.Attach(params, "slab", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry), "");
    film.assign(pixels, 0.0);
    film_samples.assign(pixels, 0);
    std::vector<int> max_index(threads, -1), min_index(threads, 1 << 30);
    // pbrt-v4's ImageTileIntegrator::Render, with the patch's calls
    int waveStart = 0, waveEnd = 1, nextWaveSize = 1;
    while (waveStart < spp) {
      const int offset = begin_wave ? registry.BeginWave(spp) : 0;
      std::vector<std::thread> pool;
      for (int w = 0; w < threads; ++w)
        pool.emplace_back([&, w] {
          for (int px = w; px < pixels; px += threads)
            for (int i = waveStart; i < waveEnd; ++i) {
              const double L = Sample(mm, px, i + offset);
              if (!registry.FilmTakesSamples()) {
                min_index[w] = std::min(min_index[w], i + offset);
                continue;
              }
              max_index[w] = std::max(max_index[w], i + offset);
              film[px] += L;
              film_samples[px] += 1;
            }
        });
      for (auto &t : pool) t.join();
      ++waves;
      ASSERT_EQ(registry.EndPassAll(begin_wave ? waveEnd - waveStart : 0), PNT_OK);
      if (offset > 0) continue;
      waveStart = waveEnd;
      waveEnd = std::min(spp, waveEnd + nextWaveSize);
      nextWaveSize = std::min(2 * nextWaveSize, 64);
    }
    for (int w = 0; w < threads; ++w) {
      max_image_index = std::max(max_image_index, max_index[w]);
      min_learning_index = std::min(min_learning_index, min_index[w]);
    }
    for (const auto &r : mm.get()->history()) {
      kinds.push_back(r.kind);
      probes.push_back(r.probes);
    }
    const pnt::Grid &g = mm.get()->grid();
    grid.assign(g.majorants(), g.majorants() + g.cell_count());
  }

  // The image mean and its standard error over pixels (all pixels see the
  // same medium: the pixel estimates are i.i.d.).
  void Mean(double *mean, double *se) const {
    double s = 0, s2 = 0;
    for (int p = 0; p < pixels; ++p) {
      const double v = film[p] / film_samples[p];
      s += v, s2 += v * v;
    }
    *mean = s / pixels;
    *se = std::sqrt((s2 / pixels - *mean * *mean) / (pixels - 1));
  }
  int Count(pnt::WaveKind k) const { return int(std::count(kinds.begin(), kinds.end(), k)); }
};

}  // namespace

TEST(PbrtLearning, WaveCountIsPbrts) {
  EXPECT_EQ(pnt::PbrtWaveCount(1), 1u);
  EXPECT_EQ(pnt::PbrtWaveCount(2), 2u);
  EXPECT_EQ(pnt::PbrtWaveCount(64), 7u);   // 1 1 2 4 8 16 32
  EXPECT_EQ(pnt::PbrtWaveCount(256), 10u); // ... 64 64 64
}

TEST(PbrtLearning, DiscoveryThenImageWithExactlySppSamples) {
  Render r;
  r.Run();
  const int d = r.Count(pnt::WaveKind::kDiscovery), w = r.Count(pnt::WaveKind::kWarmup);
  EXPECT_GE(d, 1);
  EXPECT_LE(d, 4);
  EXPECT_EQ(r.Count(pnt::WaveKind::kImage), 7);
  EXPECT_EQ(r.waves, d + w + 7);
  // learning waves come first (a prefix: D..D W..W I..I)
  for (size_t i = 0; i < r.kinds.size(); ++i)
    EXPECT_EQ(r.kinds[i], i < size_t(d) ? pnt::WaveKind::kDiscovery
                          : i < size_t(d + w) ? pnt::WaveKind::kWarmup
                                              : pnt::WaveKind::kImage);
  for (int p = 0; p < r.pixels; ++p) ASSERT_EQ(r.film_samples[p], r.spp);
  EXPECT_EQ(r.max_image_index, r.spp - 1);     // the image's indices 0..spp-1
  EXPECT_EQ(r.min_learning_index, r.spp);      // learning waves: spp, spp+1, ...
}

TEST(PbrtLearning, DiscoveryStopsByTheBudget) {
  // 2^3 cells: budget 16 x 8 = 128 evaluations, less than round 1 costs
  // (64 rays, several probes each + tracking): exactly one round.
  Render r;
  r.res = 2;
  r.Run();
  EXPECT_EQ(r.Count(pnt::WaveKind::kDiscovery), 1);
  for (int p = 0; p < r.pixels; ++p) ASSERT_EQ(r.film_samples[p], r.spp);
}

TEST(PbrtLearning, DiscoveryShareProbesAHashedShareOfTheRays) {
  // 1024 rays, one segment each at the initial majorant in round 1 (16^3
  // cells, all at 0.01): share 0.25 probes about a quarter of them.
  Render all, quarter;
  all.pixels = quarter.pixels = 1024;
  all.spp = quarter.spp = 4;
  quarter.share = 0.25f;
  all.Run();
  quarter.Run();
  ASSERT_EQ(all.kinds[0], pnt::WaveKind::kDiscovery);
  ASSERT_EQ(quarter.kinds[0], pnt::WaveKind::kDiscovery);
  const double ratio = double(quarter.probes[0]) / double(all.probes[0]);
  // binomial(1024 rays, 0.25): sd of the share 0.0135; 5 sd
  EXPECT_NEAR(ratio, 0.25, 0.07);
  for (int p = 0; p < quarter.pixels; ++p) ASSERT_EQ(quarter.film_samples[p], quarter.spp);
}

TEST(PbrtLearning, OffSwitchIsTheOldBehaviour) {
  Render off;
  off.learning = false;
  off.Run();
  Render old;  // the integrator without BeginWave (the earlier patch)
  old.begin_wave = false;
  old.Run();
  EXPECT_EQ(off.waves, 7);
  EXPECT_EQ(off.Count(pnt::WaveKind::kImage), 7);
  EXPECT_EQ(old.Count(pnt::WaveKind::kNone), 7);
  EXPECT_EQ(off.film, old.film);  // bit-identical estimates
  EXPECT_EQ(off.grid, old.grid);
  EXPECT_EQ(off.min_learning_index, 1 << 30);  // no learning wave
}

TEST(PbrtLearning, DeterministicAcrossThreadCounts) {
  Render one, four;
  four.threads = 4;
  one.Run();
  four.Run();
  EXPECT_EQ(one.kinds, four.kinds);
  EXPECT_EQ(one.film, four.film);
  EXPECT_EQ(one.grid, four.grid);
}

TEST(PbrtLearning, LearnedImageIsRightWherePapersMethodIsNot) {
  // 64 spp x 256 pixels through the slab; tolerance: 3 standard errors of
  // the image's own estimate; the negative control (learning off, from
  // 0.01) must miss by more than 3 of them.
  Render on, off;
  on.pixels = off.pixels = 256;
  off.learning = false;
  on.Run();
  off.Run();
  double m, se, mo, seo;
  on.Mean(&m, &se);
  off.Mean(&mo, &seo);
  EXPECT_LT(std::fabs(m - kExactT), 3.0 * se) << m << " vs " << kExactT << " se " << se;
  EXPECT_GT(std::fabs(mo - kExactT), 3.0 * seo) << mo << " vs " << kExactT << " se " << seo;
}
