// SPDX-License-Identifier: Apache-2.0
// The public error setter and the bias indicator's plumbing: recorders sum
// the path lengths trackers report, the merge (sparse and dense) adds them
// up, and the fraction says how much of the path lay in never-raised cells.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include "test_helpers.h"

TEST(SetError, FormatsReturnsStatusAndIsPerThread) {
  pnt_clear_last_error();
  EXPECT_EQ(PNT_ERROR_IO, pnt_set_error(PNT_ERROR_IO, "cannot open %s (%d)", "x.vdb", 2));
  EXPECT_STREQ("cannot open x.vdb (2)", pnt_last_error_message());
  std::string other = "unset";
  std::thread t([&] { other = pnt_last_error_message(); });
  t.join();
  EXPECT_EQ("", other);
  // An argument may be the current message (adding context to it).
  pnt_set_error(PNT_ERROR_IO, "trackers: %s", pnt_last_error_message());
  EXPECT_STREQ("trackers: cannot open x.vdb (2)", pnt_last_error_message());
  // Long messages are truncated, never overflow.
  std::string longer(2000, 'a');
  pnt_set_error(PNT_ERROR_TOO_LARGE, "%s", longer.c_str());
  EXPECT_EQ(511u, std::string(pnt_last_error_message()).size());
  EXPECT_EQ(PNT_OK, pnt_set_error(PNT_OK, nullptr));
  EXPECT_STREQ("", pnt_last_error_message());
}

TEST(GridDesc, InitBoxSetsBoxAndResolutionOverDefaults) {
  const float lo[3] = {-1.0f, 0.0f, 2.0f}, hi[3] = {1.0f, 3.0f, 4.0f};
  pnt_grid_desc d, ref;
  pnt_grid_desc_init(&ref);
  pnt_grid_desc_init_box(&d, lo, hi, 8);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(lo[a], d.box_min[a]);
    EXPECT_EQ(hi[a], d.box_max[a]);
    EXPECT_EQ(8u, d.resolution[a]);
  }
  EXPECT_EQ(PNT_DEFAULT_INITIAL_MAJORANT, d.initial_majorant);
  EXPECT_EQ(ref.delta_absolute, d.delta_absolute);
  EXPECT_EQ(ref.max_majorant, d.max_majorant);
  EXPECT_EQ(PNT_OK, pnt_grid_desc_validate(&d));
  pnt_grid_desc_init_box(&d, nullptr, nullptr, 4);  // unit box kept
  EXPECT_EQ(0.0f, d.box_min[1]);
  EXPECT_EQ(1.0f, d.box_max[1]);
  pnt_grid_desc_init_box(nullptr, lo, hi, 4);  // no-op
}

TEST(Indicator, InitialMajorantGetter) {
  pnt_grid_desc d = make_desc(2, 2, 2);
  d.initial_majorant = 0.25f;
  GridPtr g = make_grid(d);
  ASSERT_TRUE(g);
  EXPECT_EQ(0.25f, pnt_grid_initial_majorant(g.get()));
  EXPECT_EQ(0.0f, pnt_grid_initial_majorant(nullptr));
}

TEST(Indicator, RecordersSumAndMergeReportsFraction) {
  GridPtr g = make_grid(make_desc(4, 4, 4));
  ASSERT_TRUE(g);
  RecorderPtr a = make_recorder(g.get()), b = make_recorder(g.get());
  pnt_recorder_add_path(a.get(), 2.0, 1.5);
  pnt_recorder_add_path(a.get(), 1.0, 0.0);
  pnt_recorder_add_path(b.get(), 1.0, 5.0);  // initial capped at length
  pnt_recorder_counts c;
  pnt_recorder_get_counts(a.get(), &c);
  EXPECT_DOUBLE_EQ(3.0, c.path_length);
  EXPECT_DOUBLE_EQ(1.5, c.initial_path_length);
  // Invalid input is ignored and counted.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  pnt_recorder_add_path(b.get(), nan, 0.0);
  pnt_recorder_add_path(b.get(), 1.0, -1.0);
  pnt_recorder_add_path(b.get(), inf, inf);
  pnt_recorder_add_path(nullptr, 1.0, 1.0);
  pnt_recorder_get_counts(b.get(), &c);
  EXPECT_DOUBLE_EQ(1.0, c.path_length);
  EXPECT_DOUBLE_EQ(1.0, c.initial_path_length);
  EXPECT_EQ(3u, c.invalid);

  pnt_recorder *recs[] = {a.get(), b.get()};
  pnt_pass_stats st;
  ASSERT_EQ(PNT_OK, pnt_grid_end_pass(g.get(), recs, 2, &st));
  EXPECT_DOUBLE_EQ(4.0, st.path_length);
  EXPECT_DOUBLE_EQ(2.5, st.initial_path_length);
  EXPECT_DOUBLE_EQ(2.5 / 4.0, st.initial_path_fraction);
  // The merge resets the recorders' path too.
  pnt_recorder_get_counts(a.get(), &c);
  EXPECT_EQ(0.0, c.path_length);
  EXPECT_EQ(0.0, c.initial_path_length);
  ASSERT_EQ(PNT_OK, pnt_grid_end_pass(g.get(), recs, 2, &st));
  EXPECT_EQ(0.0, st.path_length);
  EXPECT_EQ(0.0, st.initial_path_fraction);  // no path: 0, not NaN
}

TEST(Indicator, DenseMergeTakesAndSanitisesDeviceCounts) {
  GridPtr g = make_grid(make_desc(2, 1, 1));
  ASSERT_TRUE(g);
  const float none[2] = {0.0f, 0.0f};
  pnt_recorder_counts c = {};
  c.path_length = 8.0;
  c.initial_path_length = 2.0;
  pnt_pass_stats st;
  ASSERT_EQ(PNT_OK, pnt_grid_end_pass_dense(g.get(), none, 2, &c, &st));
  EXPECT_DOUBLE_EQ(0.25, st.initial_path_fraction);
  c.path_length = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(PNT_OK, pnt_grid_end_pass_dense(g.get(), none, 2, &c, &st));
  EXPECT_EQ(0.0, st.path_length);
  EXPECT_EQ(0.0, st.initial_path_fraction);
  EXPECT_EQ(1u, st.invalid);
  c.path_length = 1.0;
  c.initial_path_length = 3.0;  // more initial than total: capped
  ASSERT_EQ(PNT_OK, pnt_grid_end_pass_dense(g.get(), none, 2, &c, &st));
  EXPECT_DOUBLE_EQ(1.0, st.initial_path_fraction);
}
