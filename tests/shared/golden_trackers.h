/* SPDX-License-Identifier: Apache-2.0 */
// Golden digests of tracker outputs (scalar, SIMD, OpenCL): a refactor of
// the tracking maths that is meant to change nothing must leave every
// estimate, collision, random stream, count and learned majorant
// bit-identical. The cases are fixed (seeds, media, grids); a digest is
// FNV-1a 64 over the raw bytes. Run a golden test with
// PNT_GOLDEN_PRINT=1 to print the digests it computes (to re-record them
// after a change that is MEANT to change results, and say so).
#pragma once

#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pnt/pnt_media.h>
#include <pnt/pnt_trackers.h>

// The estimators the digests were recorded with (ratio, track-length,
// residual ratio, adaptive ratio): a later estimator does not change them.
constexpr int kGoldenEstimators = 4;

// A digest as it stands in a recorded table ("0x...ull, ").
inline std::string GoldenTableEntry(uint64_t digest) {
  char hex[32];
  std::snprintf(hex, sizeof hex, "0x%016" PRIx64 "ull, ", digest);
  return hex;
}

// The table a golden test computed, printed when PNT_GOLDEN_PRINT is set.
inline void GoldenPrintTable(const std::string &table) {
  if (std::getenv("PNT_GOLDEN_PRINT")) std::fputs(table.c_str(), stderr);
}

struct GoldenHash {
  uint64_t h = 1469598103934665603ull;
  void Bytes(const void *p, size_t n) {
    const unsigned char *b = static_cast<const unsigned char *>(p);
    for (size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  template <class T> void Add(const T &v) { Bytes(&v, sizeof v); }
  template <class T> void AddAll(const std::vector<T> &v) {
    if (!v.empty()) Bytes(v.data(), v.size() * sizeof(T));
  }
  void Counts(const pnt_tracker_counts &c) {
    Add(c.evaluations);
    Add(c.exceeded);
    Add(c.invalid);
    Add(c.segments);
    Add(c.calls);
    Add(c.probes);
    Add(c.probe_exceeded);
    Add(c.path_length);
    Add(c.initial_path_length);
  }
  void Collision(const pnt_collision &c) {
    Add(c.collided);
    Add(c.clamped);
    Add(c.t);
    Bytes(c.point, sizeof c.point);
    Add(c.weight);
    Add(c.density);
    Add(c.majorant);
    Add(c.cell);
  }
};

// A density with invalid values mixed in, so the sanitising rules are part
// of the digest: at points whose position hashes to 1 of 61 it returns NaN,
// 2: -1, 3: +Inf, else the medium's density.
struct GoldenDensity {
  pnt_density_fn inner;
  void *inner_user;
};

inline float GoldenDensityFn(void *user, const float p[3]) {
  const GoldenDensity *g = static_cast<const GoldenDensity *>(user);
  uint32_t bits[3];
  std::memcpy(bits, p, sizeof bits);
  const uint32_t k = pnt_k_hash32(bits[0] ^ pnt_k_hash32(bits[1] ^ pnt_k_hash32(bits[2]))) % 61u;
  if (k == 1) return NAN;
  if (k == 2) return -1.0f;
  if (k == 3) return INFINITY;
  return g->inner(g->inner_user, p);
}

// Medium `index` of the standard set, then the hard set after it.
struct GoldenMedium {
  pnt_medium m{};
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_HARD_VOXEL_COUNT);
  explicit GoldenMedium(int index) {
    if (index < PNT_MEDIUM_STANDARD_COUNT)
      EXPECT_EQ(pnt_medium_standard((uint32_t)index, &m, voxels.data()), PNT_OK);
    else
      EXPECT_EQ(pnt_medium_hard((uint32_t)(index - PNT_MEDIUM_STANDARD_COUNT), &m, voxels.data()),
                PNT_OK);
  }
};

// The digests' grid: 8^3 cells of the unit box, initial majorant 0.5, a
// fixed majorant pattern (some cells still at 0.5, most bounding or not).
inline pnt_grid *MakeGoldenGrid() {
  pnt_grid_desc desc;
  pnt_grid_desc_init(&desc);
  desc.resolution[0] = desc.resolution[1] = desc.resolution[2] = 8;
  desc.initial_majorant = 0.5f;
  pnt_grid *grid = nullptr;
  EXPECT_EQ(pnt_grid_create(&desc, &grid), PNT_OK);
  std::vector<float> maj(pnt_grid_cell_count(grid));
  for (size_t c = 0; c < maj.size(); ++c) maj[c] = c % 7 == 0 ? 0.5f : 0.3f + 0.9f * (float)(c % 13);
  EXPECT_EQ(pnt_grid_set_majorants(grid, maj.data(), maj.size()), PNT_OK);
  return grid;
}
