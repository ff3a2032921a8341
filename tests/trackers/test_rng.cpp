// SPDX-License-Identifier: Apache-2.0
// The counter-based generator: determinism, uniformity, independent streams.
#include <pnt/pnt_trackers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

TEST(Rng, SameStreamSameNumbersDifferentStreamsDiffer) {
  pnt_rng a, b, c;
  pnt_rng_init(&a, 42, 1, 2, 3);
  pnt_rng_init(&b, 42, 1, 2, 3);
  pnt_rng_init(&c, 42, 1, 2, 4);
  int same = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint32_t x = pnt_rng_next_u32(&a);
    EXPECT_EQ(x, pnt_rng_next_u32(&b));
    same += x == pnt_rng_next_u32(&c);
  }
  EXPECT_LE(same, 1);
}

TEST(Rng, FloatsAreUniformInUnitInterval) {
  pnt_rng r;
  pnt_rng_init(&r, 7, 0, 0, 0);
  const int bins = 64, n = 1 << 20;
  std::vector<int> count(bins, 0);
  for (int i = 0; i < n; ++i) {
    const float u = pnt_rng_next_float(&r);
    ASSERT_TRUE(u >= 0.0f && u < 1.0f);
    count[int(u * bins)]++;
  }
  double chi2 = 0.0;
  const double e = double(n) / bins;
  for (int c : count) chi2 += (c - e) * (c - e) / e;
  EXPECT_LT(chi2, 120.0);  // df 63: P(chi2 > 120) ~ 2e-5
}

TEST(Rng, NeighbouringStreamsAreUncorrelated) {
  // Pixel i and pixel i+1 of the same pass: the first numbers of the two
  // streams must not be correlated (a weak generator fails this).
  const int n = 100000;
  double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  for (int i = 0; i < n; ++i) {
    pnt_rng a, b;
    pnt_rng_init(&a, 1, uint32_t(i), 5, 0);
    pnt_rng_init(&b, 1, uint32_t(i + 1), 5, 0);
    const double x = pnt_rng_next_float(&a), y = pnt_rng_next_float(&b);
    sx += x; sy += y; sxy += x * y; sxx += x * x; syy += y * y;
  }
  const double cov = sxy / n - sx / n * sy / n;
  const double corr = cov / std::sqrt((sxx / n - sx * sx / n / n) * (syy / n - sy * sy / n / n));
  EXPECT_LT(std::fabs(corr), 4.0 / std::sqrt(double(n)));
}
