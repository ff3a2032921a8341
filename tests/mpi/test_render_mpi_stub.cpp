// SPDX-License-Identifier: Apache-2.0
// pnt-render built without MPI (render_mpi_stub.cpp): one process; started
// by mpirun with K > 1 it refuses with a message instead of K copies each
// rendering the whole image over the same files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "render_dist.h"

TEST(RenderMpiStub, OneProcessWithoutMpirun) {
  for (const char *v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) unsetenv(v);
  pntr::Cluster cl;
  ASSERT_EQ(PNT_OK, cl.start(nullptr, nullptr)) << pnt_last_error_message();
  EXPECT_EQ(1, cl.size());
  EXPECT_TRUE(cl.root());
  EXPECT_EQ(nullptr, cl.exchange());
  EXPECT_EQ(5u, cl.agree(5u));
  EXPECT_TRUE(cl.same("anything"));
}

TEST(RenderMpiStub, RefusesMpirunWithSeveralProcesses) {
  setenv("OMPI_COMM_WORLD_SIZE", "3", 1);
  pntr::Cluster cl;
  EXPECT_NE(PNT_OK, cl.start(nullptr, nullptr));
  const std::string err = pnt_last_error_message();
  EXPECT_NE(std::string::npos, err.find("built without MPI")) << err;
  EXPECT_NE(std::string::npos, err.find("3 processes")) << err;
  setenv("OMPI_COMM_WORLD_SIZE", "1", 1);  // mpirun -np 1 is one process anyway
  pntr::Cluster one;
  EXPECT_EQ(PNT_OK, one.start(nullptr, nullptr));
  unsetenv("OMPI_COMM_WORLD_SIZE");
}

TEST(RenderMpiStub, RowsOfRanksCoverTheImageOnceInBlocks) {
  const int height = 37, block = 8;
  for (int size = 1; size <= 5; ++size) {
    std::vector<int> seen(height, 0);
    for (int r = 0; r < size; ++r)
      for (int y : pntr::rows_of_rank(height, block, r, size)) {
        ++seen[size_t(y)];
        EXPECT_EQ(r, (y / block) % size) << "row " << y << " of " << size << " ranks";
      }
    for (int y = 0; y < height; ++y) EXPECT_EQ(1, seen[size_t(y)]) << y;
  }
  EXPECT_EQ(37u, pntr::rows_of_rank(height, 0, 0, 1).size());  // block < 1: one row each
}
