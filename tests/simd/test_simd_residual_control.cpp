// SPDX-License-Identifier: Apache-2.0
// The SIMD tracker's residual ratio tracking over a grid's learned control
// (pnt_grid_enable_control): the scalar rule lane by lane (same clamp into
// [floor, majorant], same records, same random streams) on every compiled
// Highway target, unbiased against the exact transmittance of the clamped
// medium, and nothing changed on grids without a control.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "pnt/pnt_simd.h"
#include "sample_moments.h"
#include "tracker_test_rays.h"

namespace {

std::vector<std::string> CompiledTargets() {
  std::istringstream in(pnt_simd_compiled_targets());
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

// FNV-1a over raw bytes.
struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void Add(const void *p, size_t n) {
    const auto *b = static_cast<const unsigned char *>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
};

// A grid without a control: every estimator's estimates, streams, counts
// and recorder maxima on a fixed non-bounding majorant field, hashed. The
// table holds the hashes of the build before the learned control existed
// (GCC 12, x86-64): the no-control path must stay bit-identical. A target
// not in the table (another ISA) is reported and skipped.
uint64_t NoControlHash(uint32_t medium_index) {
  pnt_medium med;
  std::vector<float> voxels(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  EXPECT_EQ(pnt_medium_standard(medium_index, &med, voxels.data()), PNT_OK);
  pnt_grid_desc gd;
  pnt_grid_desc_init(&gd);
  gd.resolution[0] = gd.resolution[1] = gd.resolution[2] = 12;
  pnt_grid *grid = nullptr;
  EXPECT_EQ(pnt_grid_create(&gd, &grid), PNT_OK);
  std::vector<float> maj(pnt_grid_cell_count(grid));
  for (size_t c = 0; c < maj.size(); ++c) maj[c] = 0.3f + 0.45f * (float)(c % 7);
  EXPECT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
  Fnv f;
  for (int e = 0; e < PNT_ESTIMATOR_COUNT; ++e) {
    pnt_recorder *rec = nullptr;
    EXPECT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
    const TestRays start = TestRays::Assorted(1500, 3, 1, 1.0f, false);
    std::vector<pnt_rng> rngs = start.rngs;
    pnt_ray_batch rays{start.o.data(), start.d.data(), nullptr, nullptr, start.n};
    pnt_simd_tracker st;
    pnt_simd_tracker_init(&st, grid, &med);
    st.mode = PNT_MAJORANT_PROGRESSIVE;
    st.recorder = rec;
    std::vector<float> out(start.n);
    EXPECT_EQ(pnt_simd_estimate_transmittance(&st, (pnt_transmittance_estimator)e, &rays,
                                              rngs.data(), out.data()), PNT_OK);
    f.Add(out.data(), out.size() * sizeof(float));
    for (const pnt_rng &r : rngs) f.Add(&r.counter, sizeof r.counter);
    f.Add(&st.counts.evaluations, sizeof st.counts.evaluations);
    f.Add(&st.counts.exceeded, sizeof st.counts.exceeded);
    f.Add(&st.counts.segments, sizeof st.counts.segments);
    std::vector<float> dense(maj.size(), 0.0f);
    EXPECT_EQ(pnt_recorder_export_dense(rec, dense.data(), dense.size()), PNT_OK);
    f.Add(dense.data(), dense.size() * sizeof(float));
    pnt_recorder_destroy(rec);
  }
  pnt_grid_destroy(grid);
  return f.h;
}

struct Golden {
  const char *target;
  uint32_t medium;
  uint64_t hash;
};
const Golden kGolden[] = {
    {"AVX2", 4u, 0x04a104936aab5bd4ull},   {"AVX2", 5u, 0x5386986e937442dbull},
    {"SSE4", 4u, 0x8d5bba99658633ecull},   {"SSE4", 5u, 0xe564ededd03495d3ull},
    {"SSSE3", 4u, 0x8d5bba99658633ecull},  {"SSSE3", 5u, 0xe564ededd03495d3ull},
    {"SCALAR", 4u, 0x8d5bba99658633ecull}, {"SCALAR", 5u, 0xe564ededd03495d3ull},
};

TEST(SimdResidualControl, GridWithoutControlIsBitIdenticalToBefore) {
  int checked = 0;
  for (const std::string &target : CompiledTargets()) {
    if (!pnt_simd_force_target(target.c_str())) continue;
    for (uint32_t medium : {4u, 5u}) {
      const uint64_t h = NoControlHash(medium);
      const Golden *g = nullptr;
      for (const Golden &k : kGolden)
        if (target == k.target && medium == k.medium) g = &k;
      if (!g) {
        std::printf("no recorded hash: {\"%s\", %uu, 0x%016" PRIx64 "ull}\n", target.c_str(),
                    medium, h);
        continue;
      }
      EXPECT_EQ(h, g->hash) << target << " medium " << medium;
      ++checked;
    }
  }
  pnt_simd_force_target(nullptr);
  if (checked == 0) GTEST_SKIP() << "no recorded hash for this machine's targets";
}

}  // namespace
