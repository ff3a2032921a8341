// SPDX-License-Identifier: Apache-2.0
// The device clamp + record + merge gives exactly what CPU recorders give.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "pnt/pnt_opencl.h"

namespace {

struct ClFixture : ::testing::Test {
  pnt_cl_context *ctx = nullptr;
  void SetUp() override {
    pnt_cl_context_desc desc;
    pnt_cl_context_desc_init(&desc);
    ASSERT_EQ(pnt_cl_context_create(&desc, &ctx), PNT_OK)
        << pnt_last_error_message();
  }
  void TearDown() override { pnt_cl_context_destroy(ctx); }
};

pnt_grid *make_grid(uint32_t res, float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = res;
  d.initial_majorant = initial;
  pnt_grid *g = nullptr;
  EXPECT_EQ(pnt_grid_create(&d, &g), PNT_OK);
  return g;
}

TEST_F(ClFixture, ReportsDevice) {
  EXPECT_STRNE(pnt_cl_context_device_name(ctx), "");
  EXPECT_STRNE(pnt_cl_context_platform_name(ctx), "");
}

TEST_F(ClFixture, BuildErrorIsAStatusWithTheLog) {
  const char *bad = "__kernel void k(__global float *x) { x[0] = undefined_thing; }";
  EXPECT_EQ(pnt_cl_context_check_source(ctx, bad, nullptr), PNT_ERROR_CORRUPT_DATA);
  EXPECT_NE(std::strstr(pnt_cl_context_build_log(ctx), "undefined_thing"), nullptr)
      << pnt_cl_context_build_log(ctx);
  EXPECT_NE(std::strstr(pnt_last_error_message(), "build failed"), nullptr);
  const char *good = "__kernel void k(__global float *x) { x[0] = 1.0f; }";
  EXPECT_EQ(pnt_cl_context_check_source(ctx, good, nullptr), PNT_OK);
  EXPECT_EQ(pnt_cl_context_check_source(nullptr, good, nullptr),
            PNT_ERROR_INVALID_ARGUMENT);
}

TEST_F(ClFixture, ProgramIsBuiltOnceAndCached) {
  pnt_grid *grid = make_grid(4, 1.0f);
  pnt_cl_recorder *rec = nullptr;
  ASSERT_EQ(pnt_cl_recorder_create(ctx, grid, &rec), PNT_OK);
  const uint32_t cells[2] = {0, 1};
  const float dens[2] = {0.5f, 2.0f};
  const unsigned before = pnt_cl_context_build_count(ctx);
  ASSERT_EQ(pnt_cl_recorder_clamp_values(rec, cells, dens, 2, nullptr), PNT_OK);
  ASSERT_EQ(pnt_cl_recorder_clamp_values(rec, cells, dens, 2, nullptr), PNT_OK);
  EXPECT_EQ(pnt_cl_context_build_count(ctx), before + 1);
  pnt_cl_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

// Random (cell, density) pairs, with invalid values and bad cells mixed in,
// clamped once on the device and once by CPU recorders: same clamped values,
// same counts, bit-identical raised majorants.
TEST_F(ClFixture, DeviceMergeEqualsCpuMerge) {
  const uint32_t res = 24; // 13824 cells: many more than a work-group table
  pnt_grid *gpu_grid = make_grid(res, 0.5f);
  pnt_grid *cpu_grid = make_grid(res, 0.5f);
  const uint32_t n_cells = pnt_grid_cell_count(cpu_grid);
  std::mt19937 gen(1234);
  std::uniform_int_distribution<uint32_t> cell_dist(0, n_cells - 1);
  std::uniform_real_distribution<float> dens_dist(0.0f, 3.0f);

  pnt_cl_recorder *dev = nullptr;
  ASSERT_EQ(pnt_cl_recorder_create(ctx, gpu_grid, &dev), PNT_OK);
  pnt_recorder *cpu[2] = {nullptr, nullptr};
  ASSERT_EQ(pnt_recorder_create(cpu_grid, &cpu[0]), PNT_OK);
  ASSERT_EQ(pnt_recorder_create(cpu_grid, &cpu[1]), PNT_OK);

  for (int pass = 0; pass < 3; ++pass) {
    const size_t n = 200000;
    std::vector<uint32_t> cells(n);
    std::vector<float> dens(n), dev_out(n), cpu_out(n);
    for (size_t i = 0; i < n; ++i) {
      // Clustered cells so work-groups see both repeats and distinct cells.
      cells[i] = (i % 7 == 0) ? cell_dist(gen) : (uint32_t)((i / 64) % n_cells);
      dens[i] = dens_dist(gen);
      switch (i % 997) {
        case 1: dens[i] = std::numeric_limits<float>::quiet_NaN(); break;
        case 2: dens[i] = std::numeric_limits<float>::infinity(); break;
        case 3: dens[i] = -1.0f; break;
        case 4: dens[i] = -std::numeric_limits<float>::infinity(); break;
        case 5: cells[i] = n_cells + 3; break;
        default: break;
      }
    }
    ASSERT_EQ(pnt_cl_recorder_begin_pass(dev), PNT_OK);
    ASSERT_EQ(pnt_cl_recorder_clamp_values(dev, cells.data(), dens.data(), n,
                                           dev_out.data()), PNT_OK)
        << pnt_last_error_message();
    cpu_out = dens;
    pnt_clamp_n(cpu[0], cells.data(), cpu_out.data(), n / 2);
    pnt_clamp_n(cpu[1], cells.data() + n / 2, cpu_out.data() + n / 2, n - n / 2);
    for (size_t i = 0; i < n; ++i)
      ASSERT_EQ(std::memcmp(&dev_out[i], &cpu_out[i], 4), 0)
          << "value " << i << ": device " << dev_out[i] << " cpu " << cpu_out[i];

    pnt_pass_stats dev_stats, cpu_stats;
    ASSERT_EQ(pnt_cl_recorder_end_pass(dev, &dev_stats), PNT_OK)
        << pnt_last_error_message();
    ASSERT_EQ(pnt_grid_end_pass(cpu_grid, cpu, 2, &cpu_stats), PNT_OK);
    EXPECT_EQ(dev_stats.evaluations, cpu_stats.evaluations);
    EXPECT_EQ(dev_stats.clamps, cpu_stats.clamps);
    EXPECT_EQ(dev_stats.invalid, cpu_stats.invalid);
    EXPECT_EQ(dev_stats.cells_exceeded, cpu_stats.cells_exceeded);
    EXPECT_EQ(dev_stats.cells_raised, cpu_stats.cells_raised);
    EXPECT_EQ(dev_stats.max_excess, cpu_stats.max_excess);
    EXPECT_EQ(dev_stats.max_excess_cell, cpu_stats.max_excess_cell);
    EXPECT_GT(cpu_stats.cells_raised, 0u);
    ASSERT_EQ(std::memcmp(pnt_grid_majorants(gpu_grid), pnt_grid_majorants(cpu_grid),
                          (size_t)n_cells * 4), 0) << "pass " << pass;
  }
  pnt_recorder_destroy(cpu[0]);
  pnt_recorder_destroy(cpu[1]);
  pnt_cl_recorder_destroy(dev);
  pnt_grid_destroy(gpu_grid);
  pnt_grid_destroy(cpu_grid);
}

TEST_F(ClFixture, BadArgumentsAreStatuses) {
  pnt_cl_recorder *rec = nullptr;
  EXPECT_EQ(pnt_cl_recorder_create(ctx, nullptr, &rec), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(rec, nullptr);
  EXPECT_EQ(pnt_cl_recorder_begin_pass(nullptr), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_cl_recorder_end_pass(nullptr, nullptr), PNT_ERROR_INVALID_ARGUMENT);
  pnt_grid *grid = make_grid(4, 1.0f);
  ASSERT_EQ(pnt_cl_recorder_create(ctx, grid, &rec), PNT_OK);
  std::vector<float> wrong(3);
  EXPECT_EQ(pnt_cl_recorder_read_max_densities(rec, wrong.data(), 3), PNT_ERROR_MISMATCH);
  pnt_cl_recorder_destroy(rec);
  pnt_grid_destroy(grid);
}

}  // namespace
