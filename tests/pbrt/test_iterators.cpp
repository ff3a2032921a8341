// SPDX-License-Identifier: Apache-2.0
// SegmentIterator and ProgressiveIterator: pbrt-shaped segments, stock
// passthrough when not progressive, the cell remembered for the clamp.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace pnt_test;

TEST(PbrtSegmentIterator, TilesTheRayWithCellMajorantsTimesSigmaT) {
  pnt::Grid grid;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(4, 1.f), &grid), PNT_OK);
  std::vector<float> values(grid.cell_count());
  for (size_t i = 0; i < values.size(); ++i) values[i] = 1.f + float(i % 7);
  ASSERT_EQ(pnt_grid_set_majorants(grid.get(), values.data(), values.size()),
            PNT_OK);
  const float o[3] = {-0.5f, 0.3f, 0.2f}, d[3] = {1.f, 0.25f, 0.4f};
  const Spectrum4 sigma_t = Spec(1.f, 2.f, 3.f, 0.5f);
  pnt::SegmentIterator<Spectrum4, 4> it(grid.get(), o, d, 0.f, 10.f, sigma_t);
  float t0, t1;
  ASSERT_EQ(pnt_grid_clip_ray(grid.get(), o, d, 0.f, 10.f, &t0, &t1), 1);
  float last = t0;
  int n = 0;
  while (auto s = it.Next()) {
    ++n;
    EXPECT_FLOAT_EQ(s->tMin, last);
    EXPECT_LT(s->tMin, s->tMax);
    last = s->tMax;
    EXPECT_EQ(s->majorant, values[s->cell]);
    for (int i = 0; i < 4; ++i)
      EXPECT_FLOAT_EQ(s->sigma_maj[i], sigma_t[i] * s->majorant);
    const float tm = 0.5f * (s->tMin + s->tMax);
    const float p[3] = {o[0] + tm * d[0], o[1] + tm * d[1], o[2] + tm * d[2]};
    uint32_t cell;
    ASSERT_EQ(pnt_grid_cell_of_point(grid.get(), p, &cell), PNT_OK);
    EXPECT_EQ(cell, s->cell);
  }
  EXPECT_GT(n, 3);
  EXPECT_FLOAT_EQ(last, t1);
  EXPECT_FALSE(it.Next());
}

TEST(PbrtSegmentIterator, InvalidRayOrDefaultYieldsNothing) {
  pnt::Grid grid;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(4, 1.f), &grid), PNT_OK);
  const float o[3] = {NAN, 0.f, 0.f}, d[3] = {1.f, 0.f, 0.f};
  pnt::SegmentIterator<float, 1> bad(grid.get(), o, d, 0.f, 1.f, 1.f);
  EXPECT_FALSE(bad.Next());
  pnt::SegmentIterator<float, 1> none;
  EXPECT_FALSE(none.Next());
}

TEST(PbrtProgressiveIterator, NotProgressiveYieldsTheStockSegmentsExactly) {
  using It = pnt::pbrt::ProgressiveIterator<StockHomogeneousIterator, 4>;
  static_assert(std::is_same_v<pnt::pbrt::StockIterator<It>,
                               StockHomogeneousIterator>);
  static_assert(std::is_same_v<pnt::pbrt::StockIterator<StockHomogeneousIterator>,
                               StockHomogeneousIterator>);
  pnt::pbrt::MediumMajorants none;
  const Spectrum4 sigma_t = Spec(0.3f, 0.7f, 1.1f, 0.9f);
  It it(StockHomogeneousIterator(0.25f, 0.75f, sigma_t), none, XYZ{0, 0, 0},
        XYZ{1, 0, 0}, 0.25f, 0.75f, sigma_t);
  EXPECT_FALSE(it.progressive());
  auto s = it.Next();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->tMin, 0.25f);
  EXPECT_EQ(s->tMax, 0.75f);
  EXPECT_EQ(s->sigma_maj[2], 1.1f);
  EXPECT_FALSE(it.Next());

  // ClampAndRecord leaves the coefficients alone for stock iterators.
  Spectrum4 sa = Spec(5, 5, 5, 5), ss = Spec(5, 5, 5, 5);
  pnt::pbrt::ClampAndRecord(it, sa, ss, s->sigma_maj);
  EXPECT_EQ(sa[0], 5.f);
  StockHomogeneousIterator plain;
  pnt::pbrt::ClampAndRecord(plain, sa, ss, s->sigma_maj);
  EXPECT_EQ(ss[3], 5.f);

  It missed;  // SampleRay's "return {}" for a ray missing the bounds
  EXPECT_FALSE(missed.Next());
}

TEST(PbrtProgressiveIterator, ProgressiveWalksThePntGridAndClampsItsCell) {
  pnt::Registry registry;
  Params params;
  params.bools["progressive"] = true;
  params.ints["majorantres"] = {4, 2, 1};
  params.floats["initialmajorant"] = 0.5f;
  pnt::pbrt::MediumMajorants mm;
  ASSERT_EQ(mm.Attach(params, "test", Bounds{{0, 0, 0}, {2, 1, 1}}, 16, registry),
            "");
  ASSERT_TRUE(mm);
  EXPECT_EQ(mm.get()->grid().cell_count(), 8u);

  using It = pnt::pbrt::ProgressiveIterator<StockHomogeneousIterator, 4>;
  const Spectrum4 sigma_t = Spec(1.f, 1.f, 2.f, 2.f);
  It it(StockHomogeneousIterator(0.f, 2.f, sigma_t), mm, XYZ{0, 0.25f, 0.5f},
        XYZ{1, 0, 0}, 0.f, 2.f, sigma_t);
  ASSERT_TRUE(it.progressive());
  ASSERT_NE(it.recorder(), nullptr);
  int n = 0;
  while (auto s = it.Next()) {
    EXPECT_EQ(it.cell(), uint32_t(n));  // cells 0..3 along x at y, z = 0
    EXPECT_FLOAT_EQ(it.majorant(), 0.5f);
    EXPECT_FLOAT_EQ(s->sigma_maj[2], 1.f);
    Spectrum4 sa = Spec(1, 1, 2, 2), ss = Spec(1, 1, 2, 2);  // density 2
    pnt::pbrt::ClampAndRecord(it, sa, ss, s->sigma_maj);
    EXPECT_NEAR(sa[2] + ss[2], 1.f, 1e-6f);
    EXPECT_NEAR(sa[0], ss[0], 1e-7f);
    ++n;
  }
  EXPECT_EQ(n, 4);
  ASSERT_EQ(registry.EndPassAll(), PNT_OK);
  const auto &h = mm.get()->history();
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].stats.evaluations, 4u);
  EXPECT_EQ(h[0].stats.cells_raised, 4u);
  // the indicator: the whole chord (length 2) lay in initial cells
  EXPECT_NEAR(h[0].stats.path_length, 2.0, 1e-5);
  EXPECT_NEAR(h[0].stats.initial_path_fraction, 1.0, 1e-6);
  EXPECT_NE(registry.Report().find("init_path"), std::string::npos);
  EXPECT_NEAR(mm.get()->grid().majorant(2), 2.2f, 1e-5f);
  EXPECT_FLOAT_EQ(mm.get()->grid().majorant(4), 0.5f);  // y = 1 row untouched
}
