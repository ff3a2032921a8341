// SPDX-License-Identifier: Apache-2.0
// make_volumes.cpp — pnt-make-volumes: writes small test volumes (no package
// ships sample .vdb files), each as .vdb (OpenVDB) and .nvdb (NanoVDB), with
// one float fog grid named "density":
//   fog_sphere  a unit sphere whose surface is displaced by fractal noise and
//               whose inside varies (wisps up to ~3x the mean), so a constant
//               majorant is a poor fit;
//   fog_torus   a fog volume made from the level set of a triangle mesh (a
//               torus), through meshToLevelSet + sdfToFogVolume.
// Deterministic (hash noise, no RNG state), a few MB at most.
// Usage: pnt-make-volumes OUTDIR [--res N]   (N voxels across, default 64)
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/MeshToVolume.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace {

// Integer hash -> [0,1): lattice values of the value noise.
float hash3(int x, int y, int z) {
  uint32_t h = uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u ^
               uint32_t(z) * 83492791u;
  h ^= h >> 16; h *= 0x7feb352du; h ^= h >> 15; h *= 0x846ca68bu; h ^= h >> 16;
  return float(h >> 8) * (1.0f / 16777216.0f);
}

float smooth(float t) { return t * t * (3.0f - 2.0f * t); }

// Trilinear value noise in [0,1).
float value_noise(float x, float y, float z) {
  int ix = int(std::floor(x)), iy = int(std::floor(y)), iz = int(std::floor(z));
  float fx = smooth(x - float(ix)), fy = smooth(y - float(iy)), fz = smooth(z - float(iz));
  float r = 0.0f;
  for (int c = 0; c < 8; ++c) {
    int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    float w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz);
    r += w * hash3(ix + dx, iy + dy, iz + dz);
  }
  return r;
}

float fbm(float x, float y, float z) {
  float sum = 0.0f, amp = 0.5f, f = 1.0f;
  for (int o = 0; o < 4; ++o, amp *= 0.5f, f *= 2.03f)
    sum += amp * value_noise(x * f, y * f, z * f);
  return sum;  // in [0, ~0.94)
}

openvdb::FloatGrid::Ptr make_fog_sphere(int res) {
  const double voxel = 2.6 / res;  // the box [-1.3, 1.3]^3
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
  grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  grid->setName("density");
  openvdb::FloatGrid::Accessor acc = grid->getAccessor();
  const int half = res / 2;
  for (int k = -half; k <= half; ++k)
    for (int j = -half; j <= half; ++j)
      for (int i = -half; i <= half; ++i) {
        float x = float(i * voxel), y = float(j * voxel), z = float(k * voxel);
        float r = std::sqrt(x * x + y * y + z * z);
        float radius = 0.8f + 0.35f * (fbm(2.5f * x + 7.1f, 2.5f * y, 2.5f * z) - 0.45f);
        float edge = (radius - r) / 0.12f;  // soft edge over ~0.12
        if (edge <= 0.0f) continue;
        float shape = edge >= 1.0f ? 1.0f : smooth(edge);
        float wisps = fbm(5.0f * x, 5.0f * y + 3.3f, 5.0f * z);
        float d = shape * (0.25f + 2.5f * wisps * wisps * wisps * 2.0f);
        if (d > 1e-4f) acc.setValue(openvdb::Coord(i, j, k), d);
      }
  grid->pruneGrid(0.0f);
  return grid;
}

openvdb::FloatGrid::Ptr make_fog_torus(int res) {
  // A torus mesh (major radius 0.7, minor 0.3) in the box [-1.1, 1.1]^3.
  const int nu = 48, nv = 24;
  const float R = 0.7f, r = 0.3f;
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec4I> quads;
  for (int u = 0; u < nu; ++u)
    for (int v = 0; v < nv; ++v) {
      double a = 2 * M_PI * u / nu, b = 2 * M_PI * v / nv;
      points.emplace_back(float((R + r * std::cos(b)) * std::cos(a)),
                          float(r * std::sin(b)),
                          float((R + r * std::cos(b)) * std::sin(a)));
    }
  for (int u = 0; u < nu; ++u)
    for (int v = 0; v < nv; ++v) {
      int u1 = (u + 1) % nu, v1 = (v + 1) % nv;
      quads.emplace_back(unsigned(u * nv + v), unsigned(u * nv + v1),
                         unsigned(u1 * nv + v1), unsigned(u1 * nv + v));
    }
  const double voxel = 2.2 / res;
  openvdb::math::Transform::Ptr xform =
      openvdb::math::Transform::createLinearTransform(voxel);
  std::vector<openvdb::Vec3I> triangles;
  openvdb::FloatGrid::Ptr grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(
      *xform, points, triangles, quads, 3.0f);
  openvdb::tools::sdfToFogVolume(*grid);  // inside 1, smooth ramp at the surface
  grid->setName("density");
  return grid;
}

bool write_both(const openvdb::FloatGrid::Ptr &grid, const std::string &base) {
  try {
    openvdb::io::File file(base + ".vdb");
    openvdb::GridPtrVec grids{grid};
    file.write(grids);
    file.close();
    // Full checksums, so a flipped voxel byte is caught when loading.
    auto handle = nanovdb::openToNanoVDB<nanovdb::HostBuffer>(
        *grid, nanovdb::StatsMode::Default, nanovdb::ChecksumMode::Full);
    nanovdb::io::writeGrid(base + ".nvdb", handle);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "pnt-make-volumes: %s: %s\n", base.c_str(), e.what());
    return false;
  }
  std::printf("wrote %s.vdb and %s.nvdb (%llu active voxels)\n", base.c_str(),
              base.c_str(), (unsigned long long)grid->activeVoxelCount());
  return true;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help")) {
    std::fprintf(stderr, "usage: pnt-make-volumes OUTDIR [--res N]\n"
                         "writes fog_sphere.{vdb,nvdb} and fog_torus.{vdb,nvdb}\n");
    return argc < 2 ? 2 : 0;
  }
  std::string dir = argv[1];
  int res = 64;
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--res") && i + 1 < argc) {
      char *end = nullptr;
      long v = std::strtol(argv[++i], &end, 10);
      if (!end || *end || v < 8 || v > 256) {
        std::fprintf(stderr, "pnt-make-volumes: --res must be 8..256\n");
        return 2;
      }
      res = int(v);
    } else {
      std::fprintf(stderr, "pnt-make-volumes: unknown argument '%s'\n", argv[i]);
      return 2;
    }
  }
  // Create the output directory (one level) if needed.
  struct stat st;
  if (stat(dir.c_str(), &st) != 0 && mkdir(dir.c_str(), 0755) != 0) {
    std::fprintf(stderr, "pnt-make-volumes: cannot create %s\n", dir.c_str());
    return 1;
  }
  openvdb::initialize();
  bool ok = write_both(make_fog_sphere(res), dir + "/fog_sphere") &&
            write_both(make_fog_torus(res), dir + "/fog_torus");
  return ok ? 0 : 1;
}
