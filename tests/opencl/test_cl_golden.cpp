// SPDX-License-Identifier: Apache-2.0
// The OpenCL tracker's outputs (PoCL on the CPU) are bit-identical to digests
// recorded before the tracking maths moved into the kernel specification
// (pnt_kernel_spec.h): every estimator, every mode (PROGRESSIVE, then the
// learned majorants of one pass end), walk_on on and off, on the standard
// media. A device other than PoCL's CPU device only prints its digests.
#include <gtest/gtest.h>

#include "cl_test_env.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "golden_trackers.h"
#include "pnt/pnt_opencl.h"
#include "tracker_test_rays.h"

namespace {

uint64_t ClDigest(uint32_t medium_index, pnt_majorant_mode mode) {
  GoldenMedium med((int)medium_index);
  pnt_cl_medium *dev = nullptr;
  EXPECT_EQ(pnt_cl_medium_create(g_ctx, &med.m, &dev), PNT_OK) << pnt_last_error_message();
  pnt_grid *grid = MakeGoldenGrid();
  pnt_cl_recorder *rec = nullptr;
  EXPECT_EQ(pnt_cl_recorder_create(g_ctx, grid, &rec), PNT_OK);
  TestRays rays = TestRays::Assorted(400, 3, 1, 1.2f, false);
  std::vector<float> t_max(rays.n, INFINITY);
  for (size_t i = 0; i < rays.n; i += 5) t_max[i] = 1.1f;
  GoldenHash h;
  for (int pass = 0; pass < 2; ++pass) {
    for (int e = 0; e < kGoldenEstimators; ++e) {
      pnt_cl_trace_desc td;
      pnt_cl_trace_desc_init(&td);
      td.estimator = (pnt_transmittance_estimator)e;
      td.mode = mode;
      td.walk_on = pass == 0;
      std::vector<float> est(rays.n);
      h.Add(pnt_cl_estimate_transmittance(rec, dev, &td, rays.o.data(), rays.d.data(), nullptr,
                                          t_max.data(), rays.n, rays.rngs.data(), est.data()));
      h.AddAll(est);
    }
    pnt_pass_stats stats;
    EXPECT_EQ(pnt_cl_recorder_end_pass(rec, &stats), PNT_OK) << pnt_last_error_message();
    pnt_recorder_counts counts;
    pnt_cl_recorder_get_counts(rec, &counts);
    h.Add(counts.evaluations);
    h.Add(counts.clamps);
    h.Bytes(pnt_grid_majorants(grid), sizeof(float) * pnt_grid_cell_count(grid));
  }
  h.AddAll(rays.rngs);
  pnt_cl_recorder_destroy(rec);
  pnt_grid_destroy(grid);
  pnt_cl_medium_destroy(dev);
  return h.h;
}

// Recorded with PoCL's CPU device before the kernel specification.
const uint64_t kClGolden[PNT_MEDIUM_STANDARD_COUNT][3] = {
#include "golden_cl.inc"
};

TEST(ClGolden, OutputsBitIdenticalToRecorded) {
  const std::string platform = pnt_cl_context_platform_name(g_ctx);
  const bool pocl_cpu = platform.find("Portable Computing Language") != std::string::npos &&
                        !pnt_cl_context_is_gpu(g_ctx);
  std::string table;
  for (uint32_t m = 0; m < PNT_MEDIUM_STANDARD_COUNT; ++m) {
    table += "{";
    for (int mode = 0; mode < 3; ++mode) {
      const uint64_t d = ClDigest(m, (pnt_majorant_mode)mode);
      table += GoldenTableEntry(d);
      if (pocl_cpu) {
        EXPECT_EQ(d, kClGolden[m][mode]) << "medium " << m << " mode " << mode;
      }
    }
    table += "},\n";
  }
  if (!pocl_cpu) std::printf("device %s: digests only printed\n", platform.c_str());
  GoldenPrintTable(table);
}

} // namespace
