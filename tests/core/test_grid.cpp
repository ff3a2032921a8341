// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "test_helpers.h"

namespace {
const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

pnt_status create_status(const pnt_grid_desc &d) {
  pnt_grid *g = reinterpret_cast<pnt_grid *>(0x1);
  pnt_status s = pnt_grid_create(&d, &g);
  EXPECT_EQ(s == PNT_OK, g != nullptr);
  pnt_grid_destroy(g);
  return s;
}
}  // namespace

TEST(GridDesc, DefaultsAreThePapers) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  EXPECT_FLOAT_EQ(0.01f, d.initial_majorant);
  EXPECT_FLOAT_EQ(0.2f, d.delta_absolute);
  EXPECT_FLOAT_EQ(0.0f, d.delta_relative);
  EXPECT_EQ(FLT_MAX, d.max_majorant);
  EXPECT_EQ(PNT_OK, pnt_grid_desc_validate(&d));
}

TEST(GridDesc, RejectsBadInput) {
  struct Case {
    const char *what;
    void (*edit)(pnt_grid_desc &);
    pnt_status expected;
  } cases[] = {
      {"NaN box", [](pnt_grid_desc &d) { d.box_min[1] = kNaN; }, PNT_ERROR_INVALID_ARGUMENT},
      {"Inf box", [](pnt_grid_desc &d) { d.box_max[2] = kInf; }, PNT_ERROR_INVALID_ARGUMENT},
      {"empty box", [](pnt_grid_desc &d) { d.box_max[0] = d.box_min[0]; }, PNT_ERROR_INVALID_ARGUMENT},
      {"inverted box", [](pnt_grid_desc &d) { d.box_max[0] = -1; }, PNT_ERROR_INVALID_ARGUMENT},
      {"box overflowing float", [](pnt_grid_desc &d) { d.box_min[0] = -FLT_MAX; d.box_max[0] = FLT_MAX; }, PNT_ERROR_INVALID_ARGUMENT},
      {"tiny cells", [](pnt_grid_desc &d) { d.box_min[0] = 1.0f; d.box_max[0] = std::nextafter(1.0f, 2.0f); d.resolution[0] = 4096; }, PNT_ERROR_INVALID_ARGUMENT},
      {"zero resolution", [](pnt_grid_desc &d) { d.resolution[1] = 0; }, PNT_ERROR_INVALID_ARGUMENT},
      {"axis too large", [](pnt_grid_desc &d) { d.resolution[2] = PNT_MAX_RESOLUTION + 1; }, PNT_ERROR_TOO_LARGE},
      {"too many cells", [](pnt_grid_desc &d) { d.resolution[0] = d.resolution[1] = d.resolution[2] = 2048; }, PNT_ERROR_TOO_LARGE},
      {"absurd resolution", [](pnt_grid_desc &d) { d.resolution[0] = d.resolution[1] = d.resolution[2] = 0xFFFFFFFFu; }, PNT_ERROR_TOO_LARGE},
      {"zero initial", [](pnt_grid_desc &d) { d.initial_majorant = 0; }, PNT_ERROR_INVALID_ARGUMENT},
      {"negative initial", [](pnt_grid_desc &d) { d.initial_majorant = -1; }, PNT_ERROR_INVALID_ARGUMENT},
      {"NaN initial", [](pnt_grid_desc &d) { d.initial_majorant = kNaN; }, PNT_ERROR_INVALID_ARGUMENT},
      {"Inf initial", [](pnt_grid_desc &d) { d.initial_majorant = kInf; }, PNT_ERROR_INVALID_ARGUMENT},
      {"negative delta", [](pnt_grid_desc &d) { d.delta_absolute = -0.1f; }, PNT_ERROR_INVALID_ARGUMENT},
      {"NaN relative delta", [](pnt_grid_desc &d) { d.delta_relative = kNaN; }, PNT_ERROR_INVALID_ARGUMENT},
      {"Inf delta", [](pnt_grid_desc &d) { d.delta_absolute = kInf; }, PNT_ERROR_INVALID_ARGUMENT},
      {"cap below initial", [](pnt_grid_desc &d) { d.max_majorant = 0.001f; }, PNT_ERROR_INVALID_ARGUMENT},
      {"Inf cap", [](pnt_grid_desc &d) { d.max_majorant = kInf; }, PNT_ERROR_INVALID_ARGUMENT},
  };
  for (const Case &c : cases) {
    pnt_grid_desc d = make_desc(8, 8, 8);
    c.edit(d);
    pnt_clear_last_error();
    EXPECT_EQ(c.expected, create_status(d)) << c.what;
    EXPECT_EQ(c.expected, pnt_grid_desc_validate(&d)) << c.what;
    EXPECT_STRNE("", pnt_last_error_message()) << c.what;
  }
  pnt_grid *g = nullptr;
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_create(nullptr, &g));
  pnt_grid_desc d = make_desc(1, 1, 1);
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_create(&d, nullptr));
}

TEST(Grid, Creates512CubedAndAnisotropic) {
  GridPtr g = make_grid(make_desc(512, 512, 512));
  ASSERT_TRUE(g);
  EXPECT_EQ(512u * 512u * 512u, pnt_grid_cell_count(g.get()));
  EXPECT_FLOAT_EQ(0.01f, pnt_grid_majorant(g.get(), 512u * 512u * 512u - 1));
  GridPtr a = make_grid(make_desc(7, 1, 3, -2.0f, 5.0f));
  ASSERT_TRUE(a);
  EXPECT_EQ(21u, pnt_grid_cell_count(a.get()));
  EXPECT_EQ(0u, pnt_grid_pass_count(a.get()));
}

TEST(Grid, CellQueries) {
  pnt_grid_desc d = make_desc(4, 2, 8);
  d.box_min[0] = -1.0f;  // x in [-1, 1], cells 0.5 wide
  d.box_max[0] = 1.0f;
  GridPtr g = make_grid(d);
  ASSERT_TRUE(g);
  uint32_t cell = 99;
  const float p[3] = {0.1f, 0.75f, 0.99f};
  ASSERT_EQ(PNT_OK, pnt_grid_cell_of_point(g.get(), p, &cell));
  uint32_t c[3];
  ASSERT_EQ(PNT_OK, pnt_grid_cell_coords(g.get(), cell, c));
  EXPECT_EQ(2u, c[0]);
  EXPECT_EQ(1u, c[1]);
  EXPECT_EQ(7u, c[2]);
  EXPECT_EQ(2u + 4u * (1u + 2u * 7u), cell);
  float lo[3], hi[3];
  ASSERT_EQ(PNT_OK, pnt_grid_cell_bounds(g.get(), cell, lo, hi));
  EXPECT_FLOAT_EQ(0.0f, lo[0]);
  EXPECT_FLOAT_EQ(0.5f, hi[0]);
  EXPECT_FLOAT_EQ(0.5f, lo[1]);
  EXPECT_FLOAT_EQ(1.0f, hi[1]);
  // The max face belongs to the last cell; outside and NaN are errors.
  const float corner[3] = {1.0f, 1.0f, 1.0f};
  ASSERT_EQ(PNT_OK, pnt_grid_cell_of_point(g.get(), corner, &cell));
  EXPECT_EQ(pnt_grid_cell_count(g.get()) - 1, cell);
  const float outside[3] = {1.01f, 0.5f, 0.5f};
  EXPECT_EQ(PNT_ERROR_OUT_OF_RANGE, pnt_grid_cell_of_point(g.get(), outside, &cell));
  const float nan_point[3] = {kNaN, 0.5f, 0.5f};
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_cell_of_point(g.get(), nan_point, &cell));
  EXPECT_EQ(PNT_ERROR_OUT_OF_RANGE, pnt_grid_cell_coords(g.get(), 64, c));
  EXPECT_EQ(PNT_ERROR_OUT_OF_RANGE, pnt_grid_cell_bounds(g.get(), 64, lo, hi));
  EXPECT_EQ(0.0f, pnt_grid_majorant(g.get(), 64));
}

TEST(Grid, SetMajorantsAllOrNothing) {
  GridPtr g = make_grid(make_desc(2, 2, 2));
  ASSERT_TRUE(g);
  std::vector<float> v(8);
  for (int i = 0; i < 8; ++i) v[i] = 1.0f + i;
  ASSERT_EQ(PNT_OK, pnt_grid_set_majorants(g.get(), v.data(), 8));
  for (uint32_t i = 0; i < 8; ++i) EXPECT_EQ(v[i], pnt_grid_majorants(g.get())[i]);
  std::vector<float> bad = v;
  bad[5] = kNaN;
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_set_majorants(g.get(), bad.data(), 8));
  EXPECT_NE(std::string::npos, std::string(pnt_last_error_message()).find("cell 5"));
  bad[5] = 0.0f;
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_set_majorants(g.get(), bad.data(), 8));
  EXPECT_EQ(PNT_ERROR_MISMATCH, pnt_grid_set_majorants(g.get(), v.data(), 7));
  for (uint32_t i = 0; i < 8; ++i) EXPECT_EQ(v[i], pnt_grid_majorant(g.get(), i));
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_fill(g.get(), -1.0f));
  ASSERT_EQ(PNT_OK, pnt_grid_fill(g.get(), 3.0f));
  EXPECT_EQ(3.0f, pnt_grid_majorant(g.get(), 7));
}

TEST(Grid, Summary) {
  pnt_grid_desc d = make_desc(2, 1, 1, 0.0f, 2.0f);  // volume 8, two cells
  GridPtr g = make_grid(d);
  const float v[2] = {1.0f, 3.0f};
  ASSERT_EQ(PNT_OK, pnt_grid_set_majorants(g.get(), v, 2));
  pnt_grid_summary s;
  pnt_grid_summarize(g.get(), &s);
  EXPECT_EQ(1.0f, s.min_majorant);
  EXPECT_EQ(3.0f, s.max_majorant);
  EXPECT_DOUBLE_EQ(2.0, s.mean_majorant);
  EXPECT_DOUBLE_EQ(16.0, s.majorant_integral);  // 1*4 + 3*4
}
