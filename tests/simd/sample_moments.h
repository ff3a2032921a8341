/* SPDX-License-Identifier: Apache-2.0 */
// Mean and standard error of a sample, shared by the SIMD tests.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

struct Moments {
  double mean, se;
};

inline Moments Stats(const std::vector<float> &x) {
  double s = 0, s2 = 0;
  for (float v : x) {
    s += v;
    s2 += (double)v * v;
  }
  const double n = (double)x.size(), mean = s / n;
  const double var = std::max(0.0, s2 / n - mean * mean);
  return {mean, std::sqrt(var / (n - 1))};
}
