// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <thread>

#include "test_helpers.h"

TEST(Version, RuntimeMatchesHeaders) {
  EXPECT_EQ(pnt_version_number(), unsigned(PNT_VERSION_NUMBER));
  EXPECT_EQ(pnt_abi_version(), unsigned(PNT_ABI_VERSION));  // = SONAME suffix
  std::string expected = std::to_string(PNT_VERSION_MAJOR) + "." +
                         std::to_string(PNT_VERSION_MINOR) + "." +
                         std::to_string(PNT_VERSION_PATCH);
  EXPECT_EQ(expected, pnt_version_string());
}

TEST(Status, EveryCodeHasADistinctString) {
  const pnt_status all[] = {PNT_OK,
                            PNT_ERROR_INVALID_ARGUMENT,
                            PNT_ERROR_OUT_OF_MEMORY,
                            PNT_ERROR_TOO_LARGE,
                            PNT_ERROR_IO,
                            PNT_ERROR_CORRUPT_DATA,
                            PNT_ERROR_UNSUPPORTED_VERSION,
                            PNT_ERROR_MISMATCH,
                            PNT_ERROR_OUT_OF_RANGE,
                            PNT_ERROR_CANCELLED};
  for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i)
    for (size_t j = 0; j < i; ++j)
      EXPECT_STRNE(pnt_status_string(all[i]), pnt_status_string(all[j]));
  EXPECT_STREQ("unknown status", pnt_status_string(static_cast<pnt_status>(999)));
}

// PNT_ERROR_CANCELLED (9) is additive: its value and name are fixed (the
// Python bindings and pnt-render rely on them).
TEST(Status, CancelledIsNineAndNamed) {
  EXPECT_EQ(9, static_cast<int>(PNT_ERROR_CANCELLED));
  EXPECT_STREQ("cancelled", pnt_status_string(PNT_ERROR_CANCELLED));
}

TEST(Errors, MessageIsPerThread) {
  pnt_clear_last_error();
  pnt_grid *g = nullptr;
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_create(nullptr, &g));
  EXPECT_EQ(nullptr, g);
  std::string here = pnt_last_error_message();
  EXPECT_NE(std::string::npos, here.find("NULL")) << here;
  std::string other = "unset";
  std::thread t([&] { other = pnt_last_error_message(); });
  t.join();
  EXPECT_EQ("", other);  // another thread saw no failure
  pnt_clear_last_error();
  EXPECT_STREQ("", pnt_last_error_message());
}
