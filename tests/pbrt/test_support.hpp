// SPDX-License-Identifier: Apache-2.0
// test_support.hpp — small stand-ins for pbrt-v4's value types (the adapter
// is duck-typed over them) and helpers shared by the adapter's tests.
#ifndef PNT_TESTS_PBRT_SUPPORT_HPP
#define PNT_TESTS_PBRT_SUPPORT_HPP

#include <pnt/pbrt.hpp>

#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pnt_test {

// Like pbrt's SampledSpectrum: N values with operator[].
struct Spectrum4 {
  float v[4] = {0, 0, 0, 0};
  float &operator[](int i) { return v[i]; }
  float operator[](int i) const { return v[i]; }
};
inline Spectrum4 Spec(float a, float b, float c, float d) {
  Spectrum4 s;
  s.v[0] = a, s.v[1] = b, s.v[2] = c, s.v[3] = d;
  return s;
}

// Like pbrt's RayMajorantSegment and HomogeneousMajorantIterator.
struct StockSegment {
  float tMin, tMax;
  Spectrum4 sigma_maj;
};
class StockHomogeneousIterator {
 public:
  StockHomogeneousIterator() = default;
  StockHomogeneousIterator(float tMin, float tMax, Spectrum4 sigma_maj)
      : seg_{tMin, tMax, sigma_maj}, called_(false) {}
  std::optional<StockSegment> Next() {
    if (called_) return std::nullopt;
    called_ = true;
    return seg_;
  }

 private:
  StockSegment seg_{};
  bool called_ = true;
};

struct XYZ {
  float x, y, z;
};
struct Bounds {
  XYZ pMin, pMax;
};

// Like pbrt's ParameterDictionary (only what ReadSettings calls).
struct Params {
  std::map<std::string, bool> bools;
  std::map<std::string, float> floats;
  std::map<std::string, std::vector<int>> ints;
  std::map<std::string, std::string> strings;
  bool GetOneBool(const std::string &n, bool def) const {
    auto it = bools.find(n);
    return it == bools.end() ? def : it->second;
  }
  float GetOneFloat(const std::string &n, float def) const {
    auto it = floats.find(n);
    return it == floats.end() ? def : it->second;
  }
  int GetOneInt(const std::string &n, int def) const {
    auto it = ints.find(n);
    return it == ints.end() || it->second.empty() ? def : it->second[0];
  }
  std::vector<int> GetIntArray(const std::string &n) const {
    auto it = ints.find(n);
    return it == ints.end() ? std::vector<int>{} : it->second;
  }
  std::string GetOneString(const std::string &n, const std::string &def) const {
    auto it = strings.find(n);
    return it == strings.end() ? def : it->second;
  }
};

inline pnt_grid_desc UnitDesc(uint32_t res, float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init_box(&d, nullptr, nullptr, res);
  d.initial_majorant = initial;
  return d;
}

inline std::string TempPath(const std::string &name) {
  const char *dir = std::getenv("PNT_TEST_TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/" + name;
}

}  // namespace pnt_test

#endif  // PNT_TESTS_PBRT_SUPPORT_HPP
