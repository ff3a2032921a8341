// SPDX-License-Identifier: Apache-2.0
// The committed SIMD tracker (pnt_simd_object): one density source, setters
// that check and change nothing on error, validation at commit, read-only
// after commit, one object shared by threads with per-thread calls giving
// the serial results bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <thread>
#include <vector>

#include "pnt/pnt_simd.h"
#include "tracker_test_rays.h"

namespace {

struct Fixture {
  pnt_medium m{};
  std::vector<float> voxels = std::vector<float>(PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  pnt_grid *grid = nullptr;
  Fixture() {
    EXPECT_EQ(pnt_medium_standard(5, &m, voxels.data()), PNT_OK);
    pnt_grid_desc d;
    pnt_grid_desc_init(&d);
    d.resolution[0] = d.resolution[1] = d.resolution[2] = 8;
    d.initial_majorant = 2.0f;
    EXPECT_EQ(pnt_grid_create(&d, &grid), PNT_OK);
  }
  ~Fixture() { pnt_grid_destroy(grid); }
};

std::vector<float> Trace(const pnt_simd_object *obj, TestRays rays) {
  pnt_ray_batch b{rays.o.data(), rays.d.data(), nullptr, nullptr, rays.n};
  std::vector<float> out(rays.n);
  pnt_simd_call call{};
  EXPECT_EQ(pnt_simd_object_estimate_transmittance(obj, &call, PNT_ESTIMATOR_RATIO, &b,
                                                   rays.rngs.data(), out.data()),
            PNT_OK)
      << pnt_last_error_message();
  return out;
}

TEST(SimdObject, SecondDensitySourceIsRefusedAndTheFirstStays) {
  Fixture f;
  pnt_simd_object *obj = nullptr, *ref = nullptr;
  ASSERT_EQ(pnt_simd_object_create(f.grid, &obj), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_medium(obj, &f.m), PNT_OK);
  pnt_scalar_density sd{pnt_medium_density_fn, &f.m};
  const pnt_packet_density other{pnt_simd_scalar_density, &sd, 1};
  EXPECT_EQ(pnt_simd_object_set_density(obj, other), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(pnt_last_error_message(), "already has a density source"), nullptr);
  EXPECT_EQ(pnt_simd_object_set_nanovdb(obj, &f), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_object_set_medium(obj, &f.m), PNT_ERROR_INVALID_ARGUMENT);
  ASSERT_EQ(pnt_simd_object_commit(obj), PNT_OK);
  ASSERT_EQ(pnt_simd_object_create(f.grid, &ref), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_medium(ref, &f.m), PNT_OK);
  ASSERT_EQ(pnt_simd_object_commit(ref), PNT_OK);
  const TestRays rays = TestRays::Assorted(64, 1, 0, 1.0f, false);
  EXPECT_EQ(Trace(obj, rays), Trace(ref, rays)); // the medium, not the refused density
  pnt_simd_object_destroy(obj);
  pnt_simd_object_destroy(ref);
}

TEST(SimdObject, BadSettingsAreRefusedAtSetTimeAndChangeNothing) {
  Fixture f;
  pnt_simd_object *obj = nullptr;
  EXPECT_EQ(pnt_simd_object_create(nullptr, &obj), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(obj, nullptr);
  ASSERT_EQ(pnt_simd_object_create(f.grid, &obj), PNT_OK);
  EXPECT_EQ(pnt_simd_object_set_medium(obj, nullptr), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_object_set_mode(obj, (pnt_majorant_mode)77), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_object_set_adaptive_floor(obj, 0.0f), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_object_set_density_scale(obj, -1.0f), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_object_set_density_scale(obj, INFINITY), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_object_set_probes(obj, NAN, 1.0f), PNT_ERROR_INVALID_ARGUMENT);
  // No density source yet: commit refuses, the object stays settable.
  EXPECT_EQ(pnt_simd_object_commit(obj), PNT_ERROR_INVALID_ARGUMENT);
  const TestRays rays = TestRays::Assorted(8, 1, 0, 1.0f, false);
  pnt_ray_batch b{rays.o.data(), rays.d.data(), nullptr, nullptr, rays.n};
  std::vector<pnt_rng> rngs = rays.rngs;
  std::vector<float> out(rays.n, -1.0f);
  pnt_simd_call call{};
  EXPECT_EQ(pnt_simd_object_estimate_transmittance(obj, &call, PNT_ESTIMATOR_RATIO, &b,
                                                   rngs.data(), out.data()),
            PNT_ERROR_INVALID_ARGUMENT); // not committed
  EXPECT_EQ(out[0], -1.0f);
  ASSERT_EQ(pnt_simd_object_set_medium(obj, &f.m), PNT_OK);
  ASSERT_EQ(pnt_simd_object_commit(obj), PNT_OK);
  // The refused values changed nothing: the defaults trace like a fresh object.
  pnt_simd_object *fresh = nullptr;
  ASSERT_EQ(pnt_simd_object_create(f.grid, &fresh), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_medium(fresh, &f.m), PNT_OK);
  ASSERT_EQ(pnt_simd_object_commit(fresh), PNT_OK);
  EXPECT_EQ(Trace(obj, rays), Trace(fresh, rays));
  pnt_simd_object_destroy(fresh);
  pnt_simd_object_destroy(obj);
}

TEST(SimdObject, CommitValidatesAndACommittedObjectIsReadOnly) {
  Fixture f;
  pnt_medium bad = f.m;
  bad.box_min[0] = NAN;
  pnt_simd_object *obj = nullptr;
  ASSERT_EQ(pnt_simd_object_create(f.grid, &obj), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_medium(obj, &bad), PNT_OK); // checked at commit
  EXPECT_EQ(pnt_simd_object_commit(obj), PNT_ERROR_INVALID_ARGUMENT);
  pnt_simd_object_destroy(obj);
  ASSERT_EQ(pnt_simd_object_create(f.grid, &obj), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_medium(obj, &f.m), PNT_OK);
  ASSERT_EQ(pnt_simd_object_commit(obj), PNT_OK);
  EXPECT_EQ(pnt_simd_object_set_mode(obj, PNT_MAJORANT_CLAMPED), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(pnt_last_error_message(), "committed"), nullptr);
  EXPECT_EQ(pnt_simd_object_commit(obj), PNT_ERROR_INVALID_ARGUMENT);
  // PROGRESSIVE needs each call's recorder: checked per call.
  pnt_simd_object *prog = nullptr;
  ASSERT_EQ(pnt_simd_object_create(f.grid, &prog), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_medium(prog, &f.m), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_mode(prog, PNT_MAJORANT_PROGRESSIVE), PNT_OK);
  ASSERT_EQ(pnt_simd_object_commit(prog), PNT_OK);
  const TestRays rays = TestRays::Assorted(8, 1, 0, 1.0f, false);
  pnt_ray_batch b{rays.o.data(), rays.d.data(), nullptr, nullptr, rays.n};
  std::vector<pnt_rng> rngs = rays.rngs;
  std::vector<float> out(rays.n);
  pnt_simd_call call{};
  EXPECT_EQ(pnt_simd_object_estimate_transmittance(prog, &call, PNT_ESTIMATOR_RATIO, &b,
                                                   rngs.data(), out.data()),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_simd_object_estimate_transmittance(prog, nullptr, PNT_ESTIMATOR_RATIO, &b,
                                                   rngs.data(), out.data()),
            PNT_ERROR_INVALID_ARGUMENT);
  pnt_simd_object_destroy(prog);
  pnt_simd_object_destroy(obj);
  pnt_simd_object_destroy(nullptr);
}

// Four threads trace with one committed PROGRESSIVE object, each with its
// own recorder, counts and rays: each gets what it gets alone.
TEST(SimdObject, OneCommittedObjectServesManyThreads) {
  Fixture f;
  pnt_simd_object *obj = nullptr;
  ASSERT_EQ(pnt_simd_object_create(f.grid, &obj), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_medium(obj, &f.m), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_mode(obj, PNT_MAJORANT_PROGRESSIVE), PNT_OK);
  ASSERT_EQ(pnt_simd_object_set_probes(obj, 0.5f, 1.0f), PNT_OK);
  ASSERT_EQ(pnt_simd_object_commit(obj), PNT_OK);
  constexpr int kThreads = 4;
  auto run = [&](int k, std::vector<float> *out, pnt_tracker_counts *counts) {
    TestRays rays = TestRays::Assorted(2000, 2, (uint32_t)k, 1.0f, false);
    pnt_ray_batch b{rays.o.data(), rays.d.data(), nullptr, nullptr, rays.n};
    pnt_recorder *rec = nullptr;
    EXPECT_EQ(pnt_recorder_create(f.grid, &rec), PNT_OK);
    pnt_simd_call call{};
    call.recorder = rec;
    out->resize(rays.n);
    EXPECT_EQ(pnt_simd_object_estimate_transmittance(obj, &call, PNT_ESTIMATOR_ADAPTIVE_RATIO,
                                                     &b, rays.rngs.data(), out->data()),
              PNT_OK);
    *counts = call.counts;
    pnt_recorder_destroy(rec);
  };
  std::vector<float> alone[kThreads], shared[kThreads];
  pnt_tracker_counts c_alone[kThreads], c_shared[kThreads];
  for (int k = 0; k < kThreads; ++k) run(k, &alone[k], &c_alone[k]);
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) threads.emplace_back(run, k, &shared[k], &c_shared[k]);
  for (std::thread &t : threads) t.join();
  for (int k = 0; k < kThreads; ++k) {
    EXPECT_EQ(shared[k], alone[k]) << "thread " << k;
    EXPECT_EQ(c_shared[k].evaluations, c_alone[k].evaluations);
    EXPECT_EQ(c_shared[k].probes, c_alone[k].probes);
    EXPECT_GT(c_shared[k].probes, 0u);
  }
  pnt_simd_object_destroy(obj);
}

} // namespace
