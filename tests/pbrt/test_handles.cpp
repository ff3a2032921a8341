// SPDX-License-Identifier: Apache-2.0
// RAII handles: creation errors are statuses, save/load passes through.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace pnt_test;

TEST(PbrtHandles, CreateReportsBadDescriptorWithoutAborting) {
  pnt_grid_desc d = UnitDesc(4, 0.01f);
  d.initial_majorant = -1.f;
  pnt::Grid grid;
  pnt_status s = pnt::Grid::Create(d, &grid);
  EXPECT_EQ(s, PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_FALSE(grid);
  EXPECT_NE(pnt::ErrorString(s).find("invalid argument"), std::string::npos);
}

TEST(PbrtHandles, GridAndRecorderClampAndMerge) {
  pnt::Grid grid;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(2, 0.5f), &grid), PNT_OK);
  EXPECT_EQ(grid.cell_count(), 8u);
  pnt::Recorder rec;
  ASSERT_EQ(pnt::Recorder::Create(grid.get(), &rec), PNT_OK);
  EXPECT_FLOAT_EQ(rec.Clamp(3, 0.25f), 0.25f);
  EXPECT_FLOAT_EQ(rec.Clamp(3, 2.0f), 0.5f);
  EXPECT_EQ(rec.counts().evaluations, 2u);
  EXPECT_EQ(rec.counts().clamps, 1u);
  pnt_recorder *r = rec.get();
  pnt_pass_stats stats;
  ASSERT_EQ(pnt_grid_end_pass(grid.get(), &r, 1, &stats), PNT_OK);
  EXPECT_EQ(stats.cells_raised, 1u);
  EXPECT_NEAR(grid.majorant(3), 2.0f + 0.2f, 1e-6f);  // d + delta_absolute
  EXPECT_FLOAT_EQ(grid.majorant(2), 0.5f);
  EXPECT_EQ(grid.pass_count(), 1u);
}

TEST(PbrtHandles, SaveAndLoadPassThrough) {
  pnt::Grid grid;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(3, 0.01f), &grid), PNT_OK);
  std::vector<float> values(grid.cell_count());
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.5f + float(i);
  ASSERT_EQ(pnt_grid_set_majorants(grid.get(), values.data(), values.size()),
            PNT_OK);
  const std::string path = TempPath("pbrt_handles.pntgrid");
  ASSERT_EQ(grid.Save(path), PNT_OK);

  pnt::Grid loaded;
  ASSERT_EQ(pnt::Grid::Load(path, &loaded), PNT_OK);
  ASSERT_EQ(loaded.cell_count(), grid.cell_count());
  for (uint32_t c = 0; c < loaded.cell_count(); ++c)
    EXPECT_EQ(loaded.majorant(c), values[c]);

  pnt::Grid warm;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(3, 0.01f), &warm), PNT_OK);
  ASSERT_EQ(warm.LoadMajorants(path), PNT_OK);
  EXPECT_EQ(warm.majorant(7), values[7]);

  pnt::Grid other;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(4, 0.01f), &other), PNT_OK);
  EXPECT_EQ(other.LoadMajorants(path), PNT_ERROR_MISMATCH);
  EXPECT_EQ(pnt::Grid::Load(TempPath("does_not_exist.pntgrid"), &loaded),
            PNT_ERROR_IO);
  std::remove(path.c_str());
}
