// SPDX-License-Identifier: Apache-2.0
// Settings from pbrt-style parameters, the registry's report and saving.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

using namespace pnt_test;

TEST(PbrtSettings, DefaultsAreStockAndPaperValues) {
  Params p;
  pnt::Settings s;
  ASSERT_EQ(pnt::ReadSettings(p, 64, &s), "");
  EXPECT_FALSE(s.progressive);
  EXPECT_FLOAT_EQ(s.initial_majorant, 0.01f);
  EXPECT_FLOAT_EQ(s.delta_absolute, 0.2f);
  EXPECT_FLOAT_EQ(s.delta_relative, 0.f);
  EXPECT_EQ(s.resolution[0], 64u);
  EXPECT_EQ(s.resolution[2], 64u);
  EXPECT_FLOAT_EQ(s.discovery_share, 1.f);   // every ray of a discovery wave
  EXPECT_FLOAT_EQ(s.discovery_budget, 16.f); // evaluations per cell
  EXPECT_EQ(s.discovery_points, 1);          // one probe per segment per round
  pnt::pbrt::MediumMajorants mm;
  pnt::Registry registry;
  EXPECT_EQ(mm.Attach(p, "off", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry), "");
  EXPECT_FALSE(mm);  // progressive off: no grid, stock behaviour
  EXPECT_EQ(registry.size(), 0u);
}

TEST(PbrtSettings, ReadsEveryParameterAndRejectsBadOnes) {
  Params p;
  p.bools["progressive"] = true;
  p.floats["initialmajorant"] = 0.5f;
  p.floats["majorantdelta"] = 0.05f;
  p.floats["majorantdeltarelative"] = 0.1f;
  p.ints["majorantres"] = {8, 4, 2};
  p.strings["majorantfile"] = "learned.pntgrid";
  pnt::Settings s;
  ASSERT_EQ(pnt::ReadSettings(p, 16, &s), "");
  EXPECT_TRUE(s.progressive);
  EXPECT_FLOAT_EQ(s.initial_majorant, 0.5f);
  EXPECT_FLOAT_EQ(s.delta_absolute, 0.05f);
  EXPECT_FLOAT_EQ(s.delta_relative, 0.1f);
  EXPECT_EQ(s.resolution[1], 4u);
  EXPECT_EQ(s.save_path, "learned.pntgrid");

  p.floats["majorantdiscoveryshare"] = 0.f;
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");
  p.floats["majorantdiscoveryshare"] = 1.5f;
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");
  p.floats["majorantdiscoveryshare"] = 0.25f;
  p.floats["majorantdiscoverybudget"] = 0.f;
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");
  p.floats["majorantdiscoverybudget"] = 2.f;
  p.ints["majorantdiscoverypoints"] = {-1};
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");
  p.ints["majorantdiscoverypoints"] = {1};
  ASSERT_EQ(pnt::ReadSettings(p, 16, &s), "");
  EXPECT_EQ(s.discovery_points, 1);
  EXPECT_FLOAT_EQ(s.discovery_share, 0.25f);
  EXPECT_FLOAT_EQ(s.discovery_budget, 2.f);

  p.ints["majorantres"] = {8, 4};
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");
  p.ints["majorantres"] = {0};
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");

  // A bad descriptor surfaces as a message for pbrt's ErrorExit.
  p.ints["majorantres"] = {4};
  p.floats["initialmajorant"] = -1.f;
  pnt::pbrt::MediumMajorants mm;
  pnt::Registry registry;
  std::string error = mm.Attach(p, "cloud", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry);
  EXPECT_NE(error.find("cloud"), std::string::npos);
  EXPECT_FALSE(mm);
  // A degenerate medium box, too.
  p.floats["initialmajorant"] = 0.01f;
  EXPECT_NE(mm.Attach(p, "flat", Bounds{{0, 0, 0}, {1, 0, 1}}, 16, registry), "");
}

TEST(PbrtRegistry, ReportListsPassesAndSaveAllWritesBesideTheImage) {
  pnt::Registry registry;
  Params p;
  p.bools["progressive"] = true;
  p.ints["majorantres"] = {2};
  p.strings["majorantfile"] = "pbrt_registry.pntgrid";
  pnt::pbrt::MediumMajorants mm;
  ASSERT_EQ(mm.Attach(p, "uniformgrid", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry),
            "");
  std::string report = registry.Report();
  EXPECT_NE(report.find("no pass ever ended"), std::string::npos);

  pnt_recorder *rec = mm.get()->LocalRecorder();
  ASSERT_NE(rec, nullptr);
  EXPECT_EQ(mm.get()->LocalRecorder(), rec);  // same thread, same recorder
  pnt_clamp(rec, 1, 3.f);
  ASSERT_EQ(registry.EndPassAll(), PNT_OK);
  ASSERT_EQ(registry.EndPassAll(), PNT_OK);
  report = registry.Report();
  EXPECT_NE(report.find("\"uniformgrid\", grid 2x2x2"), std::string::npos);
  EXPECT_NE(report.find("total: 2 passes, 1 evaluations, 1 clamps"),
            std::string::npos)
      << report;

  const std::string image = TempPath("image.exr");
  EXPECT_EQ(registry.SaveAll(image), "");
  pnt::Grid saved;
  ASSERT_EQ(pnt::Grid::Load(TempPath("pbrt_registry.pntgrid"), &saved), PNT_OK);
  EXPECT_NEAR(saved.majorant(1), 3.2f, 1e-5f);
  EXPECT_EQ(saved.pass_count(), 2u);
  std::remove(TempPath("pbrt_registry.pntgrid").c_str());

  EXPECT_EQ(pnt::Registry::Beside("dir/x.exr", "g.pntgrid"), "dir/g.pntgrid");
  EXPECT_EQ(pnt::Registry::Beside("x.exr", "g.pntgrid"), "g.pntgrid");
  EXPECT_EQ(pnt::Registry::Beside("dir/x.exr", "/abs/g"), "/abs/g");
}

// The outlier guard rail: a 1e30 density raises its cell only to
// "majorantmax" (default 1e6), and --stats says that a cell reached it.
TEST(PbrtSettings, OutlierDensityIsCappedAndReported) {
  Params p;
  p.bools["progressive"] = true;
  p.ints["majorantres"] = {2};
  pnt::Settings s;
  ASSERT_EQ(pnt::ReadSettings(p, 16, &s), "");
  EXPECT_FLOAT_EQ(s.max_majorant, 1e6f);
  pnt::Registry registry;
  pnt::pbrt::MediumMajorants mm;
  ASSERT_EQ(mm.Attach(p, "shader", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry), "");
  pnt_clamp(mm.get()->LocalRecorder(), 3, 1e30f);
  ASSERT_EQ(registry.EndPassAll(), PNT_OK);
  EXPECT_FLOAT_EQ(mm.get()->grid().majorant(3), 1e6f);
  const std::string report = registry.Report();
  EXPECT_NE(report.find("WARNING: 1 cells reached \"majorantmax\""), std::string::npos)
      << report;
  p.floats["majorantmax"] = 0.001f;  // below the initial majorant
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");
  p.floats["majorantmax"] = std::numeric_limits<float>::infinity();
  EXPECT_NE(pnt::ReadSettings(p, 16, &s), "");
}

TEST(PbrtRegistry, WarmStartLoadsLearnedMajorants) {
  pnt::Grid grid;
  ASSERT_EQ(pnt::Grid::Create(UnitDesc(2, 0.01f), &grid), PNT_OK);
  ASSERT_EQ(pnt_grid_fill(grid.get(), 1.5f), PNT_OK);
  const std::string path = TempPath("pbrt_warm.pntgrid");
  ASSERT_EQ(grid.Save(path), PNT_OK);
  Params p;
  p.bools["progressive"] = true;
  p.ints["majorantres"] = {2};
  p.strings["loadmajorants"] = path;
  pnt::pbrt::MediumMajorants mm;
  pnt::Registry registry;
  ASSERT_EQ(mm.Attach(p, "warm", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry), "");
  EXPECT_FLOAT_EQ(mm.get()->grid().majorant(5), 1.5f);
  p.strings["loadmajorants"] = TempPath("missing.pntgrid");
  pnt::pbrt::MediumMajorants bad;
  EXPECT_NE(bad.Attach(p, "warm", Bounds{{0, 0, 0}, {1, 1, 1}}, 16, registry), "");
  std::remove(path.c_str());
}
