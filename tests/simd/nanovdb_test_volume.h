/* SPDX-License-Identifier: Apache-2.0 */
// A NanoVDB fog-volume sphere made in the test, its scalar density
// (pnt_vdb_density, read back through adapters/vdb's loader), an oracle
// majorant grid and the exact optical depth along a ray. Shared by the SIMD
// and OpenCL NanoVDB tests.
//
// Exact depth: in index space the ray is a line, and between two crossings
// of the voxel lattice planes the trilinear interpolant is a product of
// three linear functions of t (degree <= 3). 3-point Gauss-Legendre is exact
// for degree <= 5, so the sum over the pieces is the exact integral of the
// interpolated density; the only error left is the float rounding of each
// density evaluation (relative ~1e-6, so |dT| < 1e-6 * tau * T, far below
// the Monte Carlo standard errors of ~1e-3 the tests use).
#ifndef PNT_TESTS_NANOVDB_TEST_VOLUME_H
#define PNT_TESTS_NANOVDB_TEST_VOLUME_H

#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/Primitives.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "pnt/pnt.h"
#include <pnt/pnt_vdb.h>

namespace pnt_test {

struct NanoVdbSphere {
  nanovdb::GridHandle<nanovdb::HostBuffer> handle;
  const nanovdb::NanoGrid<float> *grid = nullptr;
  pnt_vdb_volume *volume = nullptr; // the same grid through pnt_vdb_load
  float lo[3], hi[3];               // pnt_vdb_bounds
  std::string error;

  // radius 1.2 (world units), voxel 0.05: ~24 voxels of radius, density 1
  // inside and a 3-voxel ramp at the surface (NanoVDB's fog sphere).
  NanoVdbSphere() {
    handle = nanovdb::createFogVolumeSphere<float>(1.2f, nanovdb::Vec3f(0.1f, -0.2f, 0.05f), 0.05,
                                                   3.0, nanovdb::Vec3d(0.0), "fog_sphere");
    grid = handle.grid<float>();
    const std::string path = "/tmp/pnt_nanovdb_sphere_" + std::to_string(getpid()) + ".nvdb";
    nanovdb::io::writeGrid(path, handle);
    if (pnt_vdb_load(path.c_str(), nullptr, &volume) != PNT_OK) error = pnt_last_error_message();
    std::remove(path.c_str());
    if (volume) pnt_vdb_bounds(volume, lo, hi);
  }
  ~NanoVdbSphere() { pnt_vdb_destroy(volume); }
  NanoVdbSphere(const NanoVdbSphere &) = delete;
  NanoVdbSphere &operator=(const NanoVdbSphere &) = delete;

  const void *data() const { return handle.data(); }

  // A res^3 majorant grid over the bounds: initial everywhere, or (oracle)
  // the largest voxel each cell's trilinear samples can read, * (1 + 1e-5).
  pnt_grid *MakeGrid(uint32_t res, float initial, bool oracle) const {
    pnt_grid_desc d;
    pnt_grid_desc_init_box(&d, lo, hi, res);
    d.initial_majorant = initial;
    pnt_grid *g = nullptr;
    if (pnt_grid_create(&d, &g) != PNT_OK) return nullptr;
    if (oracle) {
      std::vector<float> m((size_t)res * res * res);
      if (pnt_vdb_cell_maxima(volume, lo, hi, d.resolution, m.data()) != PNT_OK) return g;
      for (float &v : m) v = std::max(0.01f, v * (1.0f + 1e-5f));
      pnt_grid_set_majorants(g, m.data(), m.size());
    }
    return g;
  }

  // int mu(o + t d) dt over the part of the ray inside [lo, hi], exact up to
  // float rounding of the density (see the file comment).
  double OpticalDepth(const float o[3], const float d[3]) const {
    double t0 = 0.0, t1 = INFINITY;
    for (int k = 0; k < 3; ++k) {
      if (d[k] == 0.0f) continue;
      double a = (lo[k] - (double)o[k]) / d[k], b = (hi[k] - (double)o[k]) / d[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    if (!(t1 > t0)) return 0.0;
    // Index-space line: i(t) = A (o + t d - vec), affine in t.
    const nanovdb::Map &map = grid->map();
    std::vector<double> cuts = {t0, t1};
    for (int r = 0; r < 3; ++r) {
      double base = 0, slope = 0;
      for (int c = 0; c < 3; ++c) {
        base += map.mInvMatD[3 * r + c] * ((double)o[c] - map.mVecD[c]);
        slope += map.mInvMatD[3 * r + c] * (double)d[c];
      }
      if (slope == 0.0) continue;
      double ia = base + slope * t0, ib = base + slope * t1;
      if (ia > ib) std::swap(ia, ib);
      for (double plane = std::ceil(ia); plane <= ib; plane += 1.0)
        cuts.push_back((plane - base) / slope);
    }
    std::sort(cuts.begin(), cuts.end());
    const double x[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
    const double w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    double tau = 0.0;
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double a = std::max(t0, cuts[i]), b = std::min(t1, cuts[i + 1]);
      if (!(b > a)) continue;
      const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
      for (int q = 0; q < 3; ++q) {
        const double t = mid + half * x[q];
        const float p[3] = {(float)(o[0] + t * d[0]), (float)(o[1] + t * d[1]),
                            (float)(o[2] + t * d[2])};
        tau += half * w[q] * pnt_vdb_density(volume, p);
      }
    }
    return tau;
  }
};

// pnt_vdb_density with the pnt_density_fn signature.
inline float VdbDensityFn(void *user, const float p[3]) {
  return pnt_vdb_density(static_cast<const pnt_vdb_volume *>(user), p);
}

} // namespace pnt_test

#endif
