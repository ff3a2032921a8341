// SPDX-License-Identifier: Apache-2.0
// Segment traversal against brute-force point sampling and a reference
// slab clip, over many random rays and the awkward special cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "test_helpers.h"

namespace {
const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

std::vector<pnt_segment> walk(const pnt_grid *g, const float o[3], const float d[3],
                              float t0, float t1, pnt_status *status = nullptr) {
  pnt_segment_iterator it;
  pnt_status s = pnt_segment_iterator_init(&it, g, o, d, t0, t1);
  if (status) *status = s;
  std::vector<pnt_segment> out;
  pnt_segment seg;
  while (pnt_segment_iterator_next(&it, &seg)) {
    out.push_back(seg);
    if (out.size() > 100000) break;  // a hang guard: never reached
  }
  EXPECT_EQ(0, pnt_segment_iterator_next(&it, &seg));  // stays done
  return out;
}

// Independent reference: the clipped range in long double.
bool reference_clip(const pnt_grid_desc &desc, const float o[3], const float d[3],
                    float tmin, float tmax, double *a, double *b) {
  long double lo = tmin, hi = tmax;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0f) {
      if (o[k] < desc.box_min[k] || o[k] > desc.box_max[k]) return false;
      continue;
    }
    long double t0 = ((long double)desc.box_min[k] - o[k]) / d[k];
    long double t1 = ((long double)desc.box_max[k] - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  *a = (double)lo;
  *b = (double)hi;
  return hi > lo;
}

// Distance (in cell units) from a point to the nearest face of a cell:
// negative inside. Points within a tolerance of a face may belong to either.
double outside_distance(const pnt_grid *g, uint32_t cell, const double p[3]) {
  float lo[3], hi[3];
  pnt_grid_cell_bounds(g, cell, lo, hi);
  double worst = -1e300;
  for (int k = 0; k < 3; ++k) {
    double size = (double)hi[k] - lo[k];
    worst = std::max(worst, (lo[k] - p[k]) / size);
    worst = std::max(worst, (p[k] - hi[k]) / size);
  }
  return worst;
}

void check_ray(const pnt_grid *g, const float o[3], const float d[3], float tmin,
               float tmax, TestRng &rng) {
  pnt_grid_desc desc;
  pnt_grid_get_desc(g, &desc);
  std::vector<pnt_segment> segs = walk(g, o, d, tmin, tmax);
  double a = 0, b = 0;
  const bool hit = reference_clip(desc, o, d, tmin, tmax, &a, &b);
  const double scale = std::max({1.0, std::fabs(a), std::fabs(b)});
  if (!hit || (b - a) < 1e-6 * scale) {
    // Misses or grazes: at most a sliver may appear.
    double len = 0;
    for (auto &s : segs) len += (double)s.t1 - s.t0;
    EXPECT_LE(len, 1e-5 * scale);
    return;
  }
  ASSERT_FALSE(segs.empty());
  EXPECT_NEAR(a, segs.front().t0, 1e-6 * scale);
  EXPECT_NEAR(b, segs.back().t1, 1e-6 * scale);
  const double tol = 1e-4;  // in cell units, for float rounding of t
  for (size_t i = 0; i < segs.size(); ++i) {
    const pnt_segment &s = segs[i];
    ASSERT_GT(s.t1, s.t0);
    if (i) {
      ASSERT_EQ(segs[i - 1].t1, s.t0) << "segments must tile exactly";
    }
    ASSERT_LT(s.cell, pnt_grid_cell_count(g));
    EXPECT_EQ(pnt_grid_majorant(g, s.cell), s.majorant);
    const double tm = 0.5 * ((double)s.t0 + s.t1);
    const double mid[3] = {o[0] + tm * d[0], o[1] + tm * d[1], o[2] + tm * d[2]};
    EXPECT_LE(outside_distance(g, s.cell, mid), tol) << "segment " << i;
    if (i) {
      EXPECT_NE(segs[i - 1].cell, s.cell);
    }
  }
  // Brute force: random points along the clipped range lie in their segment.
  for (int k = 0; k < 32; ++k) {
    const double t = a + rng.uniform() * (b - a);
    auto it = std::upper_bound(segs.begin(), segs.end(), t,
                               [](double v, const pnt_segment &s) { return v < s.t1; });
    if (it == segs.end()) --it;
    const double p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    EXPECT_LE(outside_distance(g, it->cell, p), tol);
  }
}
}  // namespace

TEST(Traversal, RandomRaysMatchBruteForce) {
  pnt_grid_desc desc = make_desc(13, 7, 29);
  desc.box_min[0] = -2.0f;
  desc.box_max[2] = 3.5f;
  GridPtr g = make_grid(desc);
  ASSERT_TRUE(g);
  std::vector<float> m(pnt_grid_cell_count(g.get()));
  for (size_t i = 0; i < m.size(); ++i) m[i] = 1.0f + float(i);
  ASSERT_EQ(PNT_OK, pnt_grid_set_majorants(g.get(), m.data(), m.size()));
  TestRng rng(42);
  for (int r = 0; r < 3000; ++r) {
    float o[3], d[3];
    for (int k = 0; k < 3; ++k) {
      o[k] = rng.uniform(-4.0f, 5.0f);
      d[k] = rng.uniform(-1.0f, 1.0f);
      if (rng.uniform() < 0.15) d[k] = 0.0f;  // axis- and plane-parallel rays
    }
    if (d[0] == 0 && d[1] == 0 && d[2] == 0) d[1] = 1.0f;
    float tmin = rng.uniform() < 0.5 ? 0.0f : rng.uniform(-3.0f, 3.0f);
    float tmax = rng.uniform() < 0.3 ? kInf : tmin + rng.uniform(0.0f, 20.0f);
    check_ray(g.get(), o, d, tmin, tmax, rng);
  }
}

TEST(Traversal, RaysOnCellFacesAndInside) {
  GridPtr g = make_grid(make_desc(4, 4, 4));
  TestRng rng(7);
  // Along a face plane (y = 0.5 exactly), along an edge, starting on a face,
  // starting inside and going backwards.
  const float cases[][8] = {
      {-1, 0.5f, 0.3f, 1, 0, 0, 0, 10},    {0.3f, 0.25f, 0.75f, 0, 0, -1, -5, 5},
      {0.5f, 0.5f, 0.5f, -1, -1, -1, 0, 9}, {0.6f, 0.4f, 0.1f, -0.3f, 0.7f, 0.2f, 0, 100},
      {1, 1, 1, -1, -1, -1, 0, 2},          {0.5f, 0.5f, 0.5f, 1e-20f, 1, 0, 0, 1e30f},
  };
  for (auto &c : cases) check_ray(g.get(), c, c + 3, c[6], c[7], rng);
}

TEST(Traversal, StraightLineCellSequence) {
  GridPtr g = make_grid(make_desc(4, 1, 1));
  const float o[3] = {-1, 0.5f, 0.5f}, d[3] = {2, 0, 0};  // t in units of 2
  auto segs = walk(g.get(), o, d, 0, kInf);
  ASSERT_EQ(4u, segs.size());
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(i, segs[i].cell);
    EXPECT_FLOAT_EQ(0.5f + 0.125f * i, segs[i].t0);
    EXPECT_FLOAT_EQ(0.625f + 0.125f * i, segs[i].t1);
  }
  const float back[3] = {-1, 0, 0}, start[3] = {0.9f, 0.5f, 0.5f};
  segs = walk(g.get(), start, back, 0, kInf);
  ASSERT_EQ(4u, segs.size());
  EXPECT_EQ(3u, segs[0].cell);
  EXPECT_EQ(0u, segs[3].cell);
  EXPECT_FLOAT_EQ(0.0f, segs[0].t0);
  EXPECT_FLOAT_EQ(0.9f, segs[3].t1);
}

TEST(Traversal, EmptyAndDegenerate) {
  GridPtr g = make_grid(make_desc(3, 3, 3));
  const float o[3] = {0.5f, 0.5f, 0.5f}, d[3] = {1, 0, 0};
  pnt_status s;
  EXPECT_TRUE(walk(g.get(), o, d, 0.2f, 0.2f, &s).empty());  // zero length
  EXPECT_EQ(PNT_OK, s);
  const float far[3] = {5, 5, 5};
  EXPECT_TRUE(walk(g.get(), far, d, 0, kInf, &s).empty());  // misses
  EXPECT_EQ(PNT_OK, s);
  const float zero[3] = {0, 0, 0};
  auto segs = walk(g.get(), o, zero, 0, 3, &s);  // stationary point
  EXPECT_EQ(PNT_OK, s);
  ASSERT_EQ(1u, segs.size());
  EXPECT_EQ(13u, segs[0].cell);
  EXPECT_EQ(0.0f, segs[0].t0);
  EXPECT_EQ(3.0f, segs[0].t1);
  EXPECT_TRUE(walk(g.get(), far, zero, 0, 3, &s).empty());
}

TEST(Traversal, RejectsInvalidRays) {
  GridPtr g = make_grid(make_desc(3, 3, 3));
  const float o[3] = {0.5f, 0.5f, 0.5f}, d[3] = {1, 0, 0};
  const float nan3[3] = {kNaN, 0, 0}, inf3[3] = {0, kInf, 0};
  pnt_status s;
  EXPECT_TRUE(walk(g.get(), nan3, d, 0, 1, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_TRUE(walk(g.get(), o, nan3, 0, 1, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_TRUE(walk(g.get(), inf3, d, 0, 1, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_TRUE(walk(g.get(), o, d, kNaN, 1, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_TRUE(walk(g.get(), o, d, 0, kNaN, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_TRUE(walk(g.get(), o, d, -kInf, 1, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_TRUE(walk(g.get(), o, d, 2, 1, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_TRUE(walk(nullptr, o, d, 0, 1, &s).empty());
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, s);
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT,
            pnt_segment_iterator_init(nullptr, g.get(), o, d, 0, 1));
  float t0, t1;
  EXPECT_EQ(0, pnt_grid_clip_ray(g.get(), nan3, d, 0, 1, &t0, &t1));
  ASSERT_EQ(1, pnt_grid_clip_ray(g.get(), o, d, -kInf == 0 ? 0 : -10.0f, kInf, &t0, &t1));
  EXPECT_FLOAT_EQ(-0.5f, t0);
  EXPECT_FLOAT_EQ(0.5f, t1);
}

TEST(Traversal, SegmentCountIsBoundedOnLongRays) {
  GridPtr g = make_grid(make_desc(64, 64, 64, -1e6f, 1e6f));
  const float o[3] = {-2e6f, -1.9e6f, -1.7e6f}, d[3] = {1, 1.01f, 0.99f};
  auto segs = walk(g.get(), o, d, 0, kInf);
  EXPECT_GT(segs.size(), 60u);
  EXPECT_LE(segs.size(), 64u * 3u);
}

// Issue 12: next() on an iterator that was zero-initialised but never
// initialised (or whose init failed) yields nothing and does not crash.
TEST(Traversal, ZeroInitialisedIteratorYieldsNothing) {
  pnt_segment_iterator it;
  std::memset(&it, 0, sizeof it);
  pnt_segment seg;
  EXPECT_EQ(0, pnt_segment_iterator_next(&it, &seg));
  EXPECT_EQ(0, pnt_segment_iterator_next(&it, &seg));
  pnt_segment_iterator value_init{};
  EXPECT_EQ(0, pnt_segment_iterator_next(&value_init, &seg));
  EXPECT_EQ(0, pnt_segment_iterator_next(&value_init, nullptr));
  EXPECT_EQ(0, pnt_segment_iterator_next(nullptr, &seg));
  // A failed init leaves it finished too.
  GridPtr g = make_grid(make_desc(3, 3, 3));
  const float o[3] = {0.5f, 0.5f, 0.5f}, bad[3] = {kNaN, 1, 0};
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT,
            pnt_segment_iterator_init(&it, g.get(), o, bad, 0, 1));
  EXPECT_EQ(0, pnt_segment_iterator_next(&it, &seg));
}

// next() called inline and through a function pointer (an out-of-line
// definition, as a caller without inlining or an FFI gets) walks the same
// segments.
TEST(Traversal, ExportedDefinitionMatchesInline) {
  GridPtr g = make_grid(make_desc(9, 5, 7));
  int (*next_fn)(pnt_segment_iterator *, pnt_segment *) = &pnt_segment_iterator_next;
  const float o[3] = {-0.3f, 0.1f, 0.2f}, d[3] = {1.0f, 0.37f, 0.61f};
  pnt_segment_iterator a, b;
  ASSERT_EQ(PNT_OK, pnt_segment_iterator_init(&a, g.get(), o, d, 0, kInf));
  ASSERT_EQ(PNT_OK, pnt_segment_iterator_init(&b, g.get(), o, d, 0, kInf));
  pnt_segment sa, sb;
  int n = 0;
  for (;;) {
    const int ra = pnt_segment_iterator_next(&a, &sa), rb = next_fn(&b, &sb);
    ASSERT_EQ(ra, rb);
    if (!ra) break;
    EXPECT_EQ(sa.t0, sb.t0);
    EXPECT_EQ(sa.t1, sb.t1);
    EXPECT_EQ(sa.cell, sb.cell);
    ++n;
  }
  EXPECT_GT(n, 5);
}
