// SPDX-License-Identifier: Apache-2.0
// The SIMD tracker's outputs are bit-identical, per Highway target, to
// digests recorded before the tracking maths moved into the kernel
// specification (pnt_kernel_spec.h) and the tracker became a committed
// object: every estimator and delta free flights, every mode (PROGRESSIVE
// with discovery probes, then the learned majorants of one pass end), on
// the standard and hard media, through the medium's packet density and
// through a scalar density with invalid values mixed in. A target this CPU
// cannot run, or one without recorded digests (they were recorded on an
// AVX2 machine: AVX2, SSE4, SSSE3, SCALAR), is reported and skipped.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "golden_trackers.h"
#include "pnt/pnt_simd.h"
#include "tracker_test_rays.h"

namespace {

// The same calls through the committed object (pnt_simd_object) or the
// plain struct (pnt_simd_tracker): both must give the recorded digests.
struct Tracker {
  bool object;
  pnt_simd_tracker tr;
  pnt_simd_object *obj = nullptr;
  pnt_simd_call call{};
  Tracker(bool use_object, const pnt_simd_tracker &settings) : object(use_object), tr(settings) {
    if (!object) return;
    EXPECT_EQ(pnt_simd_object_create(tr.grid, &obj), PNT_OK);
    if (tr.density.evaluate) EXPECT_EQ(pnt_simd_object_set_density(obj, tr.density), PNT_OK);
    else EXPECT_EQ(pnt_simd_object_set_medium(obj, tr.medium), PNT_OK);
    EXPECT_EQ(pnt_simd_object_set_mode(obj, tr.mode), PNT_OK);
    EXPECT_EQ(pnt_simd_object_set_walk_on(obj, tr.walk_on), PNT_OK);
    EXPECT_EQ(pnt_simd_object_set_probes(obj, tr.probe_rate, tr.probe_decay), PNT_OK);
    EXPECT_EQ(pnt_simd_object_commit(obj), PNT_OK) << pnt_last_error_message();
    call.recorder = tr.recorder;
    call.ray_path_lengths = tr.ray_path_lengths;
    call.ray_initial_path_lengths = tr.ray_initial_path_lengths;
  }
  ~Tracker() { pnt_simd_object_destroy(obj); }
  pnt_status Estimate(int e, const pnt_ray_batch *b, pnt_rng *rngs, float *out) {
    const auto est = (pnt_transmittance_estimator)e;
    return object ? pnt_simd_object_estimate_transmittance(obj, &call, est, b, rngs, out)
                  : pnt_simd_estimate_transmittance(&tr, est, b, rngs, out);
  }
  pnt_status FreeFlight(const pnt_ray_batch *b, pnt_rng *rngs, pnt_collision *out) {
    return object ? pnt_simd_object_sample_free_flight(obj, &call, b, rngs, out)
                  : pnt_simd_sample_free_flight(&tr, b, rngs, out);
  }
  const pnt_tracker_counts &Counts() const { return object ? call.counts : tr.counts; }
};

// One (medium, mode) case, density source 0: the medium, 1: the scalar
// density with invalid values.
uint64_t SimdDigest(int medium_index, pnt_majorant_mode mode, int source, bool object) {
  GoldenMedium med(medium_index);
  GoldenDensity gd{pnt_medium_density_fn, &med.m};
  pnt_scalar_density sd{GoldenDensityFn, &gd};
  pnt_grid *grid = MakeGoldenGrid();
  pnt_recorder *rec = nullptr;
  EXPECT_EQ(pnt_recorder_create(grid, &rec), PNT_OK);
  TestRays rays = TestRays::Assorted(400, 3, 1, 1.2f, false);
  std::vector<float> t_max(rays.n, INFINITY);
  for (size_t i = 0; i < rays.n; i += 5) t_max[i] = 1.1f;
  std::vector<double> path(rays.n), initial(rays.n);
  pnt_ray_batch batch{rays.o.data(), rays.d.data(), nullptr, t_max.data(), rays.n};
  GoldenHash h;
  for (int pass = 0; pass < 2; ++pass) {
    pnt_simd_tracker settings;
    pnt_simd_tracker_init(&settings, grid, source == 0 ? &med.m : nullptr);
    pnt_simd_tracker &tr = settings;
    if (source == 1) {
      tr.density.evaluate = pnt_simd_scalar_density;
      tr.density.user = &sd;
    }
    tr.mode = mode;
    tr.walk_on = pass == 0;
    tr.ray_path_lengths = path.data();
    tr.ray_initial_path_lengths = initial.data();
    if (mode == PNT_MAJORANT_PROGRESSIVE) {
      tr.recorder = rec;
      tr.probe_rate = 0.5f;
    }
    Tracker t(object, settings);
    std::vector<float> est(rays.n);
    for (int e = 0; e < kGoldenEstimators; ++e) {
      h.Add(t.Estimate(e, &batch, rays.rngs.data(), est.data()));
      h.AddAll(est);
      h.AddAll(path);
      h.AddAll(initial);
    }
    std::vector<pnt_collision> out(rays.n);
    h.Add(t.FreeFlight(&batch, rays.rngs.data(), out.data()));
    for (const pnt_collision &c : out) h.Collision(c);
    if (mode == PNT_MAJORANT_PROGRESSIVE) {
      pnt_pass_stats stats;
      EXPECT_EQ(pnt_grid_end_pass(grid, &rec, 1, &stats), PNT_OK);
      h.Bytes(pnt_grid_majorants(grid), sizeof(float) * pnt_grid_cell_count(grid));
    }
    h.Counts(t.Counts());
  }
  h.AddAll(rays.rngs);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
  return h.h;
}

constexpr int kMedia = PNT_MEDIUM_STANDARD_COUNT + PNT_MEDIUM_HARD_COUNT;

struct TargetGolden {
  const char *target;
  uint64_t digest[kMedia][3][2];
};

// Recorded before the kernel specification, per target (this machine's).
const TargetGolden kSimdGolden[] = {
#include "golden_simd.inc"
};

TEST(SimdGolden, OutputsBitIdenticalToRecordedOnEveryTarget) {
  std::istringstream targets(pnt_simd_compiled_targets());
  std::string target, table;
  int tested = 0;
  while (targets >> target) {
    if (!pnt_simd_force_target(target.c_str())) {
      std::printf("target %s: not supported by this CPU, skipped\n", target.c_str());
      continue;
    }
    ++tested;
    const TargetGolden *golden = nullptr;
    for (const TargetGolden &g : kSimdGolden)
      if (target == g.target) golden = &g;
    if (!golden) // recorded on an AVX2 machine: AVX3 and others are reported
      std::printf("target %s: no digests recorded, only printed\n", target.c_str());
    table += "{\"" + target + "\", {";
    for (int m = 0; m < kMedia; ++m) {
      table += "{";
      for (int mode = 0; mode < 3; ++mode) {
        table += "{";
        for (int source = 0; source < 2; ++source) {
          const uint64_t d = SimdDigest(m, (pnt_majorant_mode)mode, source, false);
          const uint64_t d_object = SimdDigest(m, (pnt_majorant_mode)mode, source, true);
          table += GoldenTableEntry(d);
          EXPECT_EQ(d_object, d) << target << " medium " << m << " mode " << mode;
          if (golden) {
            EXPECT_EQ(d, golden->digest[m][mode][source])
                << target << " medium " << m << " mode " << mode << " source " << source;
          }
        }
        table += "}, ";
      }
      table += "},\n";
    }
    table += "}},\n";
  }
  pnt_simd_force_target(nullptr);
  GoldenPrintTable(table);
  EXPECT_GE(tested, 2);
}

} // namespace
