/* SPDX-License-Identifier: Apache-2.0 */
// The learned control (pnt_grid.h "Learned control"): the rule, the
// residual clamp, the merges (recorders and dense), the learning state, and
// the bad inputs of every entry point.
#include "test_helpers.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

pnt_status end_pass(pnt_grid *g, pnt_recorder *r, pnt_pass_stats *s = nullptr) {
  return pnt_grid_end_pass(g, &r, 1, s);
}

// A 4x2x2 grid at majorant 10 with a control (delta 0.2 absolute).
GridPtr control_grid() {
  pnt_grid_desc d = make_desc(4, 2, 2);
  d.initial_majorant = 10.0f;
  GridPtr g = make_grid(d);
  if (g && pnt_grid_enable_control(g.get()) != PNT_OK) return GridPtr();
  return g;
}

TEST(Control, AGridWithoutControlHasNoArraysAndItsResidualMajorantIsTheMajorant) {
  GridPtr g = make_grid(make_desc(4, 2, 2));
  EXPECT_EQ(pnt_grid_has_control(g.get()), 0);
  EXPECT_EQ(pnt_grid_controls(g.get()), nullptr);
  EXPECT_EQ(pnt_grid_floors(g.get()), nullptr);
  EXPECT_EQ(pnt_grid_residual_majorant(g.get(), 3), pnt_grid_majorant(g.get(), 3));
  EXPECT_EQ(pnt_grid_residual_majorant(g.get(), 16), 0.0f);  // out of range
  EXPECT_EQ(pnt_grid_residual_majorant(nullptr, 0), 0.0f);
  EXPECT_EQ(pnt_grid_has_control(nullptr), 0);
  EXPECT_EQ(pnt_grid_controls(nullptr), nullptr);
  EXPECT_EQ(pnt_grid_floors(nullptr), nullptr);
}

TEST(Control, EnableControlIsRefusedWithABoundRecorderAndAllowedAfterPasses) {
  EXPECT_EQ(pnt_grid_enable_control(nullptr), PNT_ERROR_INVALID_ARGUMENT);
  GridPtr g = make_grid(make_desc(4, 2, 2));
  {
    RecorderPtr r = make_recorder(g.get());
    EXPECT_EQ(pnt_grid_enable_control(g.get()), PNT_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(pnt_last_error_message(), "recorder"), nullptr);
    EXPECT_EQ(pnt_grid_has_control(g.get()), 0);  // nothing changed
  }
  // the recorder is gone: allowed again
  // a grid with passes behind it (a checkpoint's deserialized grid) may get
  // one, without evidence: control and floor 0 everywhere
  GridPtr h = make_grid(make_desc(4, 2, 2));
  ASSERT_EQ(pnt_grid_end_pass(h.get(), nullptr, 0, nullptr), PNT_OK);
  ASSERT_EQ(pnt_grid_enable_control(h.get()), PNT_OK);
  EXPECT_EQ(pnt_grid_has_control(h.get()), 1);
  for (uint32_t c = 0; c < 16; ++c)
    EXPECT_TRUE(pnt_grid_controls(h.get())[c] == 0.0f && pnt_grid_floors(h.get())[c] == 0.0f);
  ASSERT_EQ(pnt_grid_enable_control(g.get()), PNT_OK);
  EXPECT_EQ(pnt_grid_enable_control(g.get()), PNT_OK);  // again: a no-op
  EXPECT_EQ(pnt_grid_has_control(g.get()), 1);
  for (uint32_t c = 0; c < 16; ++c) {  // unobserved: plain ratio tracking
    EXPECT_EQ(pnt_grid_controls(g.get())[c], 0.0f);
    EXPECT_EQ(pnt_grid_floors(g.get())[c], 0.0f);
    EXPECT_EQ(pnt_grid_residual_majorant(g.get(), c), pnt_grid_majorant(g.get(), c));
  }
}

TEST(Control, TheRuleGivesTheLoweredMinimumAndTheClampedMean) {
  GridPtr g = control_grid();
  RecorderPtr r = make_recorder(g.get());
  EXPECT_EQ(pnt_clamp(r.get(), 3, 2.0f), 2.0f);            // no floor yet
  EXPECT_EQ(pnt_clamp_residual(r.get(), 3, 3.0f), 3.0f);
  ASSERT_EQ(end_pass(g.get(), r.get()), PNT_OK);
  EXPECT_FLOAT_EQ(pnt_grid_floors(g.get())[3], 1.8f);      // 2 - delta
  EXPECT_FLOAT_EQ(pnt_grid_controls(g.get())[3], 2.5f);    // mean of 2, 3
  EXPECT_FLOAT_EQ(pnt_grid_residual_majorant(g.get(), 3), 7.5f);  // max(10-2.5, 2.5-1.8)
  EXPECT_EQ(pnt_grid_controls(g.get())[2], 0.0f);          // not evaluated
  // an undershoot is clamped up to the floor, and lowers it next pass
  EXPECT_EQ(pnt_clamp_residual(r.get(), 3, 1.0f), 1.8f);
  pnt_recorder_counts c;
  pnt_recorder_get_counts(r.get(), &c);
  EXPECT_EQ(c.evaluations, 1u);
  EXPECT_EQ(c.clamps, 0u);  // clamps counts excess only
  // an excess as pnt_clamp: majorant returned, recorded, counted
  EXPECT_EQ(pnt_clamp_residual(r.get(), 3, 12.0f), 10.0f);
  EXPECT_EQ(pnt_recorder_max_density(r.get(), 3), 12.0f);
  // invalid values as pnt_clamp: NaN/negative -> 0 (not the floor), +Inf -> majorant
  EXPECT_EQ(pnt_clamp_residual(r.get(), 3, NAN), 0.0f);
  EXPECT_EQ(pnt_clamp_residual(r.get(), 3, -1.0f), 0.0f);
  EXPECT_EQ(pnt_clamp_residual(r.get(), 3, kInf), 10.0f);
  EXPECT_EQ(pnt_clamp_residual(r.get(), 99, 1.0f), 0.0f);
  pnt_recorder_get_counts(r.get(), &c);
  EXPECT_EQ(c.invalid, 4u);
  EXPECT_EQ(c.clamps, 1u);
  pnt_pass_stats s;
  ASSERT_EQ(end_pass(g.get(), r.get(), &s), PNT_OK);
  EXPECT_FLOAT_EQ(pnt_grid_floors(g.get())[3], 0.8f);  // 1 - delta
  EXPECT_FLOAT_EQ(pnt_grid_majorant(g.get(), 3), 12.2f);
  // mean of 2, 3, 1 and 12 clamped to the pass's majorant 10
  EXPECT_NEAR(pnt_grid_controls(g.get())[3], 4.0f, 1e-5f);
}

TEST(Control, ClampResidualOnAGridWithoutControlIsPnTClamp) {
  GridPtr a = make_grid(make_desc(4, 2, 2)), b = make_grid(make_desc(4, 2, 2));
  RecorderPtr ra = make_recorder(a.get()), rb = make_recorder(b.get());
  const float in[] = {0.0f, 0.005f, 0.5f, 3.0f, NAN, -2.0f, kInf};
  for (float x : in)
    for (uint32_t cell : {0u, 7u, 16u})
      EXPECT_EQ(pnt_clamp_residual(ra.get(), cell, x), pnt_clamp(rb.get(), cell, x));
  pnt_recorder_counts ca, cb;
  pnt_recorder_get_counts(ra.get(), &ca);
  pnt_recorder_get_counts(rb.get(), &cb);
  EXPECT_EQ(std::memcmp(&ca, &cb, sizeof ca), 0);
  ASSERT_EQ(end_pass(a.get(), ra.get()), PNT_OK);
  ASSERT_EQ(end_pass(b.get(), rb.get()), PNT_OK);
  EXPECT_EQ(std::memcmp(pnt_grid_majorants(a.get()), pnt_grid_majorants(b.get()), 64), 0);
  // record_control / export_control add nothing without a control
  pnt_recorder_record_control(ra.get(), 2, 1.0f);
  std::vector<float> mn(16, kInf);
  std::vector<double> sum(16, 0.0);
  std::vector<uint64_t> n(16, 0);
  ASSERT_EQ(pnt_recorder_export_control(ra.get(), mn.data(), sum.data(), n.data(), 16), PNT_OK);
  for (int c = 0; c < 16; ++c) EXPECT_EQ(n[c], 0u);
}

TEST(Control, InvariantHoldsWhenMajorantsAreSetBelowTheControl) {
  GridPtr g = control_grid();
  RecorderPtr r = make_recorder(g.get());
  for (float x : {4.0f, 5.0f, 6.0f}) pnt_clamp_residual(r.get(), 1, x);
  ASSERT_EQ(end_pass(g.get(), r.get()), PNT_OK);
  EXPECT_FLOAT_EQ(pnt_grid_controls(g.get())[1], 5.0f);
  ASSERT_EQ(pnt_grid_fill(g.get(), 3.0f), PNT_OK);  // below floor 3.8 and control 5
  const float m = pnt_grid_majorant(g.get(), 1), f = pnt_grid_floors(g.get())[1],
              c = pnt_grid_controls(g.get())[1];
  EXPECT_EQ(c, m);                      // pulled down
  EXPECT_FLOAT_EQ(f, 2.8f);             // lower(m)
  EXPECT_LT(f, m);                      // the residual majorant stays > 0
  EXPECT_GT(pnt_grid_residual_majorant(g.get(), 1), 0.0f);
  // and back: the evidence is kept, the rule follows the values
  ASSERT_EQ(pnt_grid_fill(g.get(), 10.0f), PNT_OK);
  EXPECT_FLOAT_EQ(pnt_grid_floors(g.get())[1], 3.8f);
  EXPECT_FLOAT_EQ(pnt_grid_controls(g.get())[1], 5.0f);
}

// Random passes on a learning grid (tightening, inference, re-inference):
// 0 <= floor <= control <= majorant and floor < majorant in every cell.
TEST(Control, InvariantHoldsOnALearningGridOverRandomPasses) {
  pnt_grid_desc d = make_desc(16, 16, 16);
  GridPtr g = make_grid(d);
  ASSERT_EQ(pnt_grid_enable_control(g.get()), PNT_OK);
  pnt_learn_desc l;
  pnt_learn_desc_init(&l);
  l.flags |= PNT_LEARN_REINFER;
  l.tighten_evaluations = 2;
  ASSERT_EQ(pnt_grid_set_learning(g.get(), &l), PNT_OK);
  RecorderPtr r = make_recorder(g.get());
  TestRng rng(5);
  for (int p = 0; p < 12; ++p) {
    for (int i = 0; i < 3000; ++i) {
      const uint32_t cell = uint32_t(rng.next() % 4096);
      const float x = float(rng.uniform()) * 8.0f * float(cell % 7);
      if (i % 3) {
        pnt_clamp_residual(r.get(), cell, x);
      } else {
        pnt_clamp(r.get(), cell, x);
      }
    }
    ASSERT_EQ(end_pass(g.get(), r.get()), PNT_OK);
    const float *m = pnt_grid_majorants(g.get()), *f = pnt_grid_floors(g.get()),
                *c = pnt_grid_controls(g.get());
    for (uint32_t k = 0; k < 4096; ++k) {
      ASSERT_GE(f[k], 0.0f) << k;
      ASSERT_LE(f[k], c[k]) << k;
      ASSERT_LE(c[k], m[k]) << k;
      ASSERT_LT(f[k], m[k]) << k;
    }
  }
}

// A paper-rule grid's boundary reruns the rule only on cells with new
// evidence or a raise: the result equals rerunning it everywhere (which a
// learning-state load does), also for a raise without control evidence.
TEST(Control, TheBoundaryUpdateOfChangedCellsEqualsAFullUpdate) {
  pnt_grid_desc d = make_desc(32, 32, 32);  // 32 control pages of 1024 cells
  d.initial_majorant = 0.5f;
  GridPtr g = make_grid(d);
  ASSERT_EQ(pnt_grid_enable_control(g.get()), PNT_OK);
  RecorderPtr r = make_recorder(g.get());
  TestRng rng(17);
  const uint32_t n = 32 * 32 * 32;
  for (int p = 0; p < 6; ++p) {
    for (int i = 0; i < 2000; ++i) {  // a few pages per pass
      const uint32_t cell = uint32_t((rng.next() % 3) * 4096 * (p % 3 + 1) % (6 * 4096) +
                                     rng.next() % 4096);  // pages 0..5
      pnt_clamp_residual(r.get(), cell, float(rng.uniform()) * 3.0f);
    }
    // a raise without control evidence in its page (a vectorised tracker's
    // pnt_recorder_record): cell 7 * 4096 saw 3.0 in pass 0, the fill puts
    // its floor at lower(1) = 0.8, and the raise in pass 1 must free it
    if (p == 0) {
      pnt_clamp_residual(r.get(), 7 * 4096, 3.0f);
    } else if (p == 1) {
      RecorderPtr v = make_recorder(g.get());  // no control page of cell 7 * 4096
      pnt_recorder_record(v.get(), 7 * 4096, 10.0f);
      ASSERT_EQ(end_pass(g.get(), v.get()), PNT_OK);
      EXPECT_FLOAT_EQ(pnt_grid_floors(g.get())[7 * 4096], 2.8f);  // the raise freed it
    }
    ASSERT_EQ(end_pass(g.get(), r.get()), PNT_OK);
    if (p == 0) {
      ASSERT_EQ(pnt_grid_fill(g.get(), 1.0f), PNT_OK);
      EXPECT_FLOAT_EQ(pnt_grid_floors(g.get())[7 * 4096], 0.8f);
    }
    const std::vector<float> c(pnt_grid_controls(g.get()), pnt_grid_controls(g.get()) + n),
        f(pnt_grid_floors(g.get()), pnt_grid_floors(g.get()) + n);
    std::vector<unsigned char> st(pnt_grid_learning_state_size(g.get()));
    ASSERT_EQ(pnt_grid_save_learning_state(g.get(), st.data(), st.size(), nullptr), PNT_OK);
    ASSERT_EQ(pnt_grid_load_learning_state(g.get(), st.data(), st.size()), PNT_OK);
    EXPECT_EQ(std::memcmp(c.data(), pnt_grid_controls(g.get()), 4 * n), 0) << p;
    EXPECT_EQ(std::memcmp(f.data(), pnt_grid_floors(g.get()), 4 * n), 0) << p;
  }
}

// The merge of several recorders is independent of how the evaluations were
// split (fixed-point sums): bit-identical controls and floors.
TEST(Control, TheMergeDoesNotDependOnTheSplitBetweenRecorders) {
  GridPtr a = control_grid(), b = control_grid();
  RecorderPtr ra = make_recorder(a.get()), rb1 = make_recorder(b.get()),
              rb2 = make_recorder(b.get());
  TestRng rng(9);
  for (int i = 0; i < 20000; ++i) {
    const uint32_t cell = uint32_t(rng.next() % 16);
    const float x = float(rng.uniform()) * 13.0f;
    pnt_clamp_residual(ra.get(), cell, x);
    pnt_clamp_residual(i % 3 ? rb1.get() : rb2.get(), cell, x);
  }
  ASSERT_EQ(end_pass(a.get(), ra.get()), PNT_OK);
  pnt_recorder *both[2] = {rb2.get(), rb1.get()};
  ASSERT_EQ(pnt_grid_end_pass(b.get(), both, 2, nullptr), PNT_OK);
  EXPECT_EQ(std::memcmp(pnt_grid_controls(a.get()), pnt_grid_controls(b.get()), 64), 0);
  EXPECT_EQ(std::memcmp(pnt_grid_floors(a.get()), pnt_grid_floors(b.get()), 64), 0);
  EXPECT_EQ(std::memcmp(pnt_grid_majorants(a.get()), pnt_grid_majorants(b.get()), 64), 0);
}

TEST(Control, PlainDenseEndPassesRefuseAControlGridAndChangeNothing) {
  GridPtr g = control_grid();
  std::vector<float> mx(16, 0.0f), seen(16, 0.0f);
  std::vector<uint64_t> n(16, 0);
  mx[2] = 20.0f;
  EXPECT_EQ(pnt_grid_end_pass_dense(g.get(), mx.data(), 16, nullptr, nullptr),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(pnt_last_error_message(), "end_pass_dense_control"), nullptr);
  EXPECT_EQ(pnt_grid_end_pass_dense_observed(g.get(), mx.data(), seen.data(), n.data(), 16,
                                             nullptr, nullptr),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_grid_pass_count(g.get()), 0u);
  EXPECT_EQ(pnt_grid_majorant(g.get(), 2), 10.0f);
}

// Dense control statistics from export_control give the recorder merge's
// grid: same floors and majorants bit for bit, the controls up to the
// rounding of the summed doubles.
TEST(Control, DenseControlEndPassEqualsTheRecorderMerge) {
  for (int learning = 0; learning < 2; ++learning) {
    GridPtr a = control_grid(), b = control_grid();
    if (learning) {
      pnt_learn_desc l;
      pnt_learn_desc_init(&l);
      ASSERT_EQ(pnt_grid_set_learning(a.get(), &l), PNT_OK);
      ASSERT_EQ(pnt_grid_set_learning(b.get(), &l), PNT_OK);
    }
    RecorderPtr ra1 = make_recorder(a.get()), ra2 = make_recorder(a.get());
    TestRng rng(3);
    for (int p = 0; p < 3; ++p) {
      for (int i = 0; i < 5000; ++i) {
        const uint32_t cell = uint32_t(rng.next() % 12);  // cells 12..15 never seen
        const float x = float(rng.uniform()) * 14.0f + float(cell);
        pnt_clamp_residual(i & 1 ? ra1.get() : ra2.get(), cell, x);
      }
      std::vector<float> mx(16, 0.0f), smax(16, 0.0f), smin(16, kInf);
      std::vector<uint64_t> scount(16, 0), ccount(16, 0);
      std::vector<double> ssum(16, 0.0);
      for (pnt_recorder *r : {ra1.get(), ra2.get()}) {
        ASSERT_EQ(pnt_recorder_export_dense(r, mx.data(), 16), PNT_OK);
        ASSERT_EQ(pnt_recorder_export_observations(r, smax.data(), scount.data(), 16), PNT_OK);
        ASSERT_EQ(pnt_recorder_export_control(r, smin.data(), ssum.data(), ccount.data(), 16),
                  PNT_OK);
      }
      pnt_recorder *both[2] = {ra1.get(), ra2.get()};
      ASSERT_EQ(pnt_grid_end_pass(a.get(), both, 2, nullptr), PNT_OK);
      ASSERT_EQ(pnt_grid_end_pass_dense_control(b.get(), mx.data(),
                                                learning ? smax.data() : nullptr,
                                                learning ? scount.data() : nullptr, smin.data(),
                                                ssum.data(), ccount.data(), 16, nullptr, nullptr),
                PNT_OK);
      EXPECT_EQ(std::memcmp(pnt_grid_majorants(a.get()), pnt_grid_majorants(b.get()), 64), 0);
      EXPECT_EQ(std::memcmp(pnt_grid_floors(a.get()), pnt_grid_floors(b.get()), 64), 0);
      for (uint32_t c = 0; c < 16; ++c)
        EXPECT_NEAR(pnt_grid_controls(a.get())[c], pnt_grid_controls(b.get())[c],
                    1e-5f * pnt_grid_controls(a.get())[c])
            << c;
    }
    EXPECT_GT(pnt_grid_floors(a.get())[11], 10.0f);
    EXPECT_EQ(pnt_grid_controls(a.get())[13], 0.0f);
  }
}

TEST(Control, DenseControlEndPassRejectsBadInputAndChangesNothing) {
  GridPtr g = control_grid(), plain = make_grid(make_desc(4, 2, 2));
  std::vector<float> mx(16, 0.0f), smax(16, 0.0f), smin(16, kInf);
  std::vector<uint64_t> scount(16, 0), ccount(16, 0);
  std::vector<double> ssum(16, 0.0);
  mx[0] = 30.0f;
  smin[1] = 0.5f;
  ccount[1] = 1;
  ssum[1] = 0.5;
  auto call = [&](pnt_grid *grid, const float *a, const float *b, const uint64_t *c,
                  const float *d, const double *e, const uint64_t *f, uint64_t n) {
    return pnt_grid_end_pass_dense_control(grid, a, b, c, d, e, f, n, nullptr, nullptr);
  };
  EXPECT_EQ(call(nullptr, mx.data(), nullptr, nullptr, smin.data(), ssum.data(), ccount.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(call(g.get(), nullptr, nullptr, nullptr, smin.data(), ssum.data(), ccount.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(call(g.get(), mx.data(), nullptr, nullptr, nullptr, ssum.data(), ccount.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(call(g.get(), mx.data(), nullptr, nullptr, smin.data(), nullptr, ccount.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(call(g.get(), mx.data(), nullptr, nullptr, smin.data(), ssum.data(), nullptr, 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(call(g.get(), mx.data(), smax.data(), nullptr, smin.data(), ssum.data(),
                 ccount.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);  // only one of seen_max / seen_count
  EXPECT_EQ(call(g.get(), mx.data(), nullptr, nullptr, smin.data(), ssum.data(), ccount.data(), 15),
            PNT_ERROR_MISMATCH);
  EXPECT_EQ(call(plain.get(), mx.data(), nullptr, nullptr, smin.data(), ssum.data(),
                 ccount.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);  // no control
  for (float bad : {NAN, -1.0f}) {
    std::vector<float> b = smin;
    b[5] = bad;
    EXPECT_EQ(call(g.get(), mx.data(), nullptr, nullptr, b.data(), ssum.data(), ccount.data(), 16),
              PNT_ERROR_INVALID_ARGUMENT);
  }
  for (double bad : {double(NAN), -1.0, double(kInf)}) {
    std::vector<double> b = ssum;
    b[5] = bad;
    EXPECT_EQ(call(g.get(), mx.data(), nullptr, nullptr, smin.data(), b.data(), ccount.data(), 16),
              PNT_ERROR_INVALID_ARGUMENT);
  }
  EXPECT_EQ(pnt_grid_pass_count(g.get()), 0u);
  EXPECT_EQ(pnt_grid_majorant(g.get(), 0), 10.0f);
  EXPECT_EQ(pnt_grid_floors(g.get())[1], 0.0f);
  ASSERT_EQ(call(g.get(), mx.data(), nullptr, nullptr, smin.data(), ssum.data(), ccount.data(), 16),
            PNT_OK);
  EXPECT_FLOAT_EQ(pnt_grid_floors(g.get())[1], 0.3f);
  EXPECT_FLOAT_EQ(pnt_grid_controls(g.get())[1], 0.5f);
  EXPECT_FLOAT_EQ(pnt_grid_majorant(g.get(), 0), 30.2f);
}

TEST(Control, ExportAndRecordControlRejectBadInput) {
  GridPtr g = control_grid();
  RecorderPtr r = make_recorder(g.get());
  std::vector<float> mn(16, kInf);
  std::vector<double> sum(16, 0.0);
  std::vector<uint64_t> n(16, 0);
  EXPECT_EQ(pnt_recorder_export_control(nullptr, mn.data(), sum.data(), n.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_recorder_export_control(r.get(), nullptr, sum.data(), n.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_recorder_export_control(r.get(), mn.data(), nullptr, n.data(), 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_recorder_export_control(r.get(), mn.data(), sum.data(), nullptr, 16),
            PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_recorder_export_control(r.get(), mn.data(), sum.data(), n.data(), 17),
            PNT_ERROR_MISMATCH);
  pnt_recorder_record_control(nullptr, 0, 1.0f);  // no crash
  pnt_recorder_record_control(r.get(), 16, 1.0f);   // bad cell: invalid
  pnt_recorder_record_control(r.get(), 2, NAN);     // invalid density: nothing
  pnt_recorder_record_control(r.get(), 2, -1.0f);
  pnt_recorder_record_control(r.get(), 2, kInf);
  pnt_recorder_record_control(r.get(), 4, 3.0f);
  pnt_recorder_counts c;
  pnt_recorder_get_counts(r.get(), &c);
  EXPECT_EQ(c.invalid, 1u);
  EXPECT_EQ(c.evaluations, 0u);  // counts nothing
  ASSERT_EQ(pnt_recorder_export_control(r.get(), mn.data(), sum.data(), n.data(), 16), PNT_OK);
  EXPECT_EQ(n[2], 0u);
  EXPECT_EQ(n[4], 1u);
  EXPECT_EQ(mn[4], 3.0f);
  EXPECT_NEAR(sum[4], 3.0, 1e-5);
  EXPECT_EQ(pnt_recorder_max_density(r.get(), 4), 0.0f);  // no excess recorded
}

TEST(Control, LearningStateRoundTripsWithTheControl) {
  for (int learning = 0; learning < 2; ++learning) {
    GridPtr a = control_grid(), b = control_grid();
    pnt_learn_desc l;
    pnt_learn_desc_init(&l);
    if (learning) {
      ASSERT_EQ(pnt_grid_set_learning(a.get(), &l), PNT_OK);
      ASSERT_EQ(pnt_grid_set_learning(b.get(), &l), PNT_OK);
    }
    RecorderPtr r = make_recorder(a.get());
    for (float x : {2.0f, 3.0f, 7.0f}) pnt_clamp_residual(r.get(), 5, x);
    ASSERT_EQ(end_pass(a.get(), r.get()), PNT_OK);
    const uint64_t n = pnt_grid_learning_state_size(a.get());
    ASSERT_GT(n, 0u);
    std::vector<unsigned char> buf(n);
    uint64_t written = 0;
    ASSERT_EQ(pnt_grid_save_learning_state(a.get(), buf.data(), n, &written), PNT_OK);
    EXPECT_EQ(written, n);
    // a bad control entry (negative lowest density of cell 0) changes nothing
    std::vector<unsigned char> bad = buf;
    const float neg = -1.0f;
    std::memcpy(bad.data() + n - 16 * 20, &neg, 4);
    EXPECT_EQ(pnt_grid_load_learning_state(b.get(), bad.data(), n), PNT_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(pnt_grid_controls(b.get())[5], 0.0f);
    ASSERT_EQ(pnt_grid_load_learning_state(b.get(), buf.data(), n), PNT_OK);
    EXPECT_EQ(std::memcmp(pnt_grid_controls(a.get()), pnt_grid_controls(b.get()), 64), 0);
    EXPECT_EQ(std::memcmp(pnt_grid_floors(a.get()), pnt_grid_floors(b.get()), 64), 0);
    EXPECT_FLOAT_EQ(pnt_grid_controls(b.get())[5], 4.0f);
    // the next pass continues from the same evidence on both
    RecorderPtr rb = make_recorder(b.get());
    RecorderPtr ra = std::move(r);
    pnt_clamp_residual(ra.get(), 5, 1.0f);
    pnt_clamp_residual(rb.get(), 5, 1.0f);
    ASSERT_EQ(end_pass(a.get(), ra.get()), PNT_OK);
    ASSERT_EQ(end_pass(b.get(), rb.get()), PNT_OK);
    EXPECT_EQ(std::memcmp(pnt_grid_controls(a.get()), pnt_grid_controls(b.get()), 64), 0);
    EXPECT_EQ(std::memcmp(pnt_grid_floors(a.get()), pnt_grid_floors(b.get()), 64), 0);
    // a state with a control does not load on a grid without one (and back)
    GridPtr plain = make_grid(make_desc(4, 2, 2));
    if (learning) {
      ASSERT_EQ(pnt_grid_set_learning(plain.get(), &l), PNT_OK);
      EXPECT_EQ(pnt_grid_load_learning_state(plain.get(), buf.data(), n), PNT_ERROR_MISMATCH);
      const uint64_t m = pnt_grid_learning_state_size(plain.get());
      std::vector<unsigned char> other(m);
      ASSERT_EQ(pnt_grid_save_learning_state(plain.get(), other.data(), m, nullptr), PNT_OK);
      EXPECT_EQ(pnt_grid_load_learning_state(b.get(), other.data(), m), PNT_ERROR_MISMATCH);
    } else {
      EXPECT_EQ(pnt_grid_learning_state_size(plain.get()), 0u);
      EXPECT_EQ(pnt_grid_load_learning_state(plain.get(), buf.data(), n),
                PNT_ERROR_INVALID_ARGUMENT);
    }
  }
}

// A version-1 state (learning part only, before the control) still loads on
// a learning grid, with or without a control, and leaves the control alone.
TEST(Control, VersionOneLearningStatesStillLoad) {
  GridPtr a = make_grid(make_desc(4, 2, 2));
  pnt_learn_desc l;
  pnt_learn_desc_init(&l);
  ASSERT_EQ(pnt_grid_set_learning(a.get(), &l), PNT_OK);
  RecorderPtr r = make_recorder(a.get());
  pnt_clamp(r.get(), 3, 2.0f);
  ASSERT_EQ(end_pass(a.get(), r.get()), PNT_OK);
  const uint64_t n = pnt_grid_learning_state_size(a.get());
  std::vector<unsigned char> v1(n);
  ASSERT_EQ(pnt_grid_save_learning_state(a.get(), v1.data(), n, nullptr), PNT_OK);
  v1[6] = '1';  // the version-1 magic; its header word 12..15 was reserved
  std::memset(v1.data() + 12, 0, 4);
  GridPtr b = make_grid(make_desc(4, 2, 2));
  ASSERT_EQ(pnt_grid_set_learning(b.get(), &l), PNT_OK);
  ASSERT_EQ(pnt_grid_load_learning_state(b.get(), v1.data(), n), PNT_OK);
  EXPECT_EQ(std::memcmp(pnt_grid_cell_flags(a.get()), pnt_grid_cell_flags(b.get()), 16), 0);
  GridPtr c = control_grid();
  ASSERT_EQ(pnt_grid_set_learning(c.get(), &l), PNT_OK);
  ASSERT_EQ(pnt_grid_load_learning_state(c.get(), v1.data(), n), PNT_OK);
  EXPECT_FALSE(pnt_grid_cell_unobserved(c.get(), 3));
  EXPECT_EQ(pnt_grid_controls(c.get())[3], 0.0f);  // control as it was
}

// A failed control-page allocation (address space limited in a child
// process) counts as dropped, and at the boundary the floors of that page's
// cells go to 0, the safe side (a lost undershoot could otherwise keep a
// too-high floor); pages that were allocated keep their evidence.
#if defined(__SANITIZE_ADDRESS__)
#define PNT_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PNT_TEST_ASAN 1
#endif
#endif

int lost_page_child() {
  pnt_grid_desc d = make_desc(64, 64, 64);  // 256 control pages of 1024 cells
  d.initial_majorant = 10.0f;
  pnt_grid *g = nullptr;
  if (pnt_grid_create(&d, &g) != PNT_OK || pnt_grid_enable_control(g) != PNT_OK) return 2;
  const uint32_t n = pnt_grid_cell_count(g);
  {  // every cell: lowest 5 from a crafted state, so every floor is 4.8
    std::vector<unsigned char> st(pnt_grid_learning_state_size(g));
    if (pnt_grid_save_learning_state(g, st.data(), st.size(), nullptr) != PNT_OK) return 3;
    const float five = 5.0f;
    const uint64_t one = 1;
    const double sum = 5.0;
    for (uint32_t c = 0; c < n; ++c) {
      std::memcpy(st.data() + 16 + 4 * size_t(c), &five, 4);
      std::memcpy(st.data() + 16 + 4 * size_t(n) + 8 * size_t(c), &one, 8);
      std::memcpy(st.data() + 16 + 12 * size_t(n) + 8 * size_t(c), &sum, 8);
    }
    if (pnt_grid_load_learning_state(g, st.data(), st.size()) != PNT_OK) return 4;
  }
  if (std::fabs(pnt_grid_floors(g)[0] - 4.8f) > 1e-6f) return 5;
  pnt_recorder *r = nullptr;
  if (pnt_recorder_create(g, &r) != PNT_OK) return 6;
  pnt_clamp_residual(r, 7, 6.0f);  // page 0 allocated while memory is plentiful
  long pages = 0;
  if (FILE *f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  if (pages <= 0) return 7;
  const rlim_t limit = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + (1u << 20);
  const struct rlimit rl = {limit, limit};
  if (setrlimit(RLIMIT_AS, &rl) != 0) return 8;
  // Use up what the allocator still holds: memory freed by earlier tests in
  // this process would otherwise serve the next pages without new address
  // space, and the limit would bite late or never (it depended on test order).
  // Bounded, for allocators that ignore the limit (valgrind's).
  size_t held = 0;
  void *chain = nullptr;
  while (held < (size_t(256) << 20)) {
    void **block = static_cast<void **>(std::malloc(4096));
    if (!block) break;
    *block = chain;
    chain = block;
    held += 4096;
  }
  if (held >= (size_t(256) << 20)) return 77;  // the limit is not enforced here
  pnt_clamp_residual(r, 1 * 1024 + 7, 6.0f);
  pnt_recorder_counts c;
  pnt_recorder_get_counts(r, &c);
  if (c.dropped != 1) return 9;  // the limit did not bite
  const uint32_t lost = 1;
  while (chain) {  // the merge may allocate: give the memory back first
    void *next = *static_cast<void **>(chain);
    std::free(chain);
    chain = next;
  }
  if (pnt_grid_end_pass(g, &r, 1, nullptr) != PNT_OK) return 10;
  const float *f = pnt_grid_floors(g);
  for (uint32_t i = 0; i < 1024; ++i)
    if (f[lost * 1024 + i] != 0.0f) return 11;          // the lost page: floor 0
  if (std::fabs(f[0 * 1024 + 7] - 4.8f) > 1e-6f) return 12;  // kept its evidence
  if (std::fabs(f[(lost + 1) * 1024] - 4.8f) > 1e-6f) return 13;  // untouched page
  return 0;
}

TEST(Control, AFailedPageAllocationCountsAsDroppedAndSetsThoseFloorsToZero) {
#ifdef PNT_TEST_ASAN
  GTEST_SKIP() << "an address-space limit does not work under AddressSanitizer";
#endif
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) _exit(lost_page_child());
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "the allocator ignores an address-space limit here";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "child failed at step " << WEXITSTATUS(status);
}

}  // namespace
