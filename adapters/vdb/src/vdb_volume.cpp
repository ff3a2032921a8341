// SPDX-License-Identifier: Apache-2.0
// vdb_volume.cpp — a float fog volume held as an in-memory NanoVDB grid:
// loading (.nvdb here, .vdb through vdb_openvdb.cpp), trilinear sampling,
// bounds, and the per-cell voxel maxima of the oracle majorant.
#include <pnt/pnt_vdb.h>
#include "vdb_internal.h"

#include <nanovdb/NanoVDB.h>
#include <iostream>  // GridValidator.h uses std::cerr without including it
#include <nanovdb/util/GridValidator.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/SampleFromVoxels.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

struct pnt_vdb_volume {
  nanovdb::GridHandle<nanovdb::HostBuffer> handle;
  const nanovdb::NanoGrid<float> *grid = nullptr;
  float lo[3], hi[3];
  float max_value = 0.0f;
};

namespace {

// Reports through pnt's one per-thread error channel.
pnt_status fail(pnt_status status, const std::string &msg) {
  return pnt_set_error(status, "%s", msg.c_str());
}

bool ends_with(const std::string &s, const char *suffix) {
  size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// A FIFO or device would block NanoVDB's reader (or never end): only
// regular files are read.
bool regular_file(const std::string &path, std::string *err) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    *err = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st;
  const bool ok = fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  close(fd);
  if (!ok) *err = path + ": not a regular file (a directory, FIFO or device)";
  return ok;
}

bool read_nanovdb(const std::string &path, const std::string &grid_name,
                  nanovdb::GridHandle<nanovdb::HostBuffer> *out,
                  std::string *err) {
  if (!regular_file(path, err)) return false;
  try {
    if (grid_name.empty()) {
      // First float grid of the file.
      std::vector<nanovdb::io::GridMetaData> meta =
          nanovdb::io::readGridMetaData(path);
      for (size_t i = 0; i < meta.size(); ++i)
        if (meta[i].gridType == nanovdb::GridType::Float) {
          *out = nanovdb::io::readGrid<nanovdb::HostBuffer>(path, i);
          return true;
        }
      *err = path + ": no float grid in the file";
      return false;
    }
    *out = nanovdb::io::readGrid<nanovdb::HostBuffer>(path, grid_name);
    if (!*out) {
      *err = path + ": no grid named \"" + grid_name + "\"";
      return false;
    }
    return true;
  } catch (const std::exception &e) {
    *err = path + ": " + e.what();
    return false;
  }
}

// World-space bounds of an index-space box, conservative for any affine map.
void index_box_to_world(const nanovdb::NanoGrid<float> *grid,
                        const nanovdb::Vec3f &a, const nanovdb::Vec3f &b,
                        float lo[3], float hi[3]) {
  for (int k = 0; k < 3; ++k) { lo[k] = INFINITY; hi[k] = -INFINITY; }
  for (int c = 0; c < 8; ++c) {
    nanovdb::Vec3f p((c & 1) ? b[0] : a[0], (c & 2) ? b[1] : a[1],
                     (c & 4) ? b[2] : a[2]);
    nanovdb::Vec3f w = grid->indexToWorldF(p);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], w[k]);
      hi[k] = std::max(hi[k], w[k]);
    }
  }
}

// Checks NanoVDB data before anything reads it: the grid fits its buffer,
// its structure (magic, version, class, type, node pointers within the
// buffer) and its checksum (full when the writer stored one: pnt-make-volumes
// does) are valid, and its index box is sane.
bool validate_grid(const nanovdb::GridHandle<nanovdb::HostBuffer> &handle,
                   const nanovdb::NanoGrid<float> &grid, std::string *err) {
  if (grid.gridSize() > handle.size() || grid.gridSize() < sizeof(grid)) {
    *err = "corrupt NanoVDB data: the grid claims " + std::to_string(grid.gridSize()) +
           " bytes, the buffer has " + std::to_string(handle.size());
    return false;
  }
  std::string why = nanovdb::GridValidator<float>::check(grid, true);
  if (!why.empty()) {
    *err = "corrupt NanoVDB data: " + why;
    return false;
  }
  const nanovdb::CoordBBox &ib = grid.indexBBox();
  for (int k = 0; k < 3; ++k)
    if (!ib.empty() && (ib.min()[k] < -(1 << 30) || ib.max()[k] > (1 << 30))) {
      *err = "corrupt NanoVDB data: index box beyond +-2^30";
      return false;
    }
  return true;
}

// The root's statistics hold the largest value when the writer computed
// them (OpenVDB->NanoVDB does by default); otherwise scan the voxels.
float largest_value(const nanovdb::NanoGrid<float> &grid) {
  if (grid.hasMinMax()) return grid.tree().root().maximum();
  auto acc = grid.getAccessor();
  float mx = 0.0f;
  for (auto it = grid.indexBBox().begin(); it; ++it) mx = std::max(mx, acc.getValue(*it));
  return mx;
}

}  // namespace

extern "C" pnt_status pnt_vdb_load(const char *path, const char *grid_name,
                                   pnt_vdb_volume **out) {
  if (!out) return fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_vdb_load: NULL output");
  *out = nullptr;
  if (!path) return fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_vdb_load: NULL path");
  std::string p(path), name(grid_name ? grid_name : ""), msg;
  nanovdb::GridHandle<nanovdb::HostBuffer> handle;
  bool ok;
  if (ends_with(p, ".vdb"))
    ok = regular_file(p, &msg) && pnt_vdb_detail::read_openvdb(p, name, &handle, &msg);
  else if (ends_with(p, ".nvdb"))
    ok = read_nanovdb(p, name, &handle, &msg);
  else {
    msg = p + ": unknown volume format (expected .vdb or .nvdb)";
    ok = false;
  }
  if (!ok) return fail(PNT_ERROR_IO, msg);
  const nanovdb::NanoGrid<float> *grid = handle.grid<float>();
  if (!grid) return fail(PNT_ERROR_CORRUPT_DATA, p + ": the grid is not a float grid");
  if (!validate_grid(handle, *grid, &msg)) return fail(PNT_ERROR_CORRUPT_DATA, p + ": " + msg);
  if (grid->isLevelSet())
    return fail(PNT_ERROR_INVALID_ARGUMENT, p + ": the grid is a level set, not a fog volume");
  pnt_vdb_volume *v = new (std::nothrow) pnt_vdb_volume;
  if (!v) return fail(PNT_ERROR_OUT_OF_MEMORY, p + ": out of memory");
  v->handle = std::move(handle);
  v->grid = v->handle.grid<float>();
  const nanovdb::CoordBBox &ib = v->grid->indexBBox();
  if (ib.empty() || v->grid->activeVoxelCount() == 0) {
    delete v;
    return fail(PNT_ERROR_INVALID_ARGUMENT, p + ": the grid has no active voxels");
  }
  // A trilinear sample at index x reads voxels floor(x) and floor(x)+1, so a
  // voxel at i contributes on (i-1, i+1): pad the active box by one voxel.
  nanovdb::Vec3f a(float(ib.min()[0] - 1), float(ib.min()[1] - 1),
                   float(ib.min()[2] - 1));
  nanovdb::Vec3f b(float(ib.max()[0] + 1), float(ib.max()[1] + 1),
                   float(ib.max()[2] + 1));
  index_box_to_world(v->grid, a, b, v->lo, v->hi);
  const float mx = largest_value(*v->grid);
  if (!std::isfinite(mx)) {
    delete v;
    return fail(PNT_ERROR_CORRUPT_DATA, p + ": the grid holds non-finite values (maximum " +
                                            std::to_string(mx) + ")");
  }
  v->max_value = std::max(0.0f, mx);
  *out = v;
  return PNT_OK;
}

extern "C" void pnt_vdb_destroy(pnt_vdb_volume *volume) { delete volume; }

extern "C" void pnt_vdb_bounds(const pnt_vdb_volume *v, float lo[3],
                               float hi[3]) {
  for (int k = 0; k < 3; ++k) { lo[k] = v->lo[k]; hi[k] = v->hi[k]; }
}

extern "C" float pnt_vdb_max_value(const pnt_vdb_volume *v) {
  return v->max_value;
}

extern "C" const void *pnt_vdb_nanovdb_grid(const pnt_vdb_volume *v) {
  return v ? static_cast<const void *>(v->grid) : nullptr;
}

extern "C" float pnt_vdb_density(const pnt_vdb_volume *v, const float p[3]) {
  // A fresh accessor per call keeps the volume shareable by all threads.
  auto acc = v->grid->getAccessor();
  auto sampler = nanovdb::createSampler<1>(acc);
  nanovdb::Vec3f ip = v->grid->worldToIndexF(nanovdb::Vec3f(p[0], p[1], p[2]));
  float d = sampler(ip);
  return d > 0.0f ? d : 0.0f;  // fog volumes are non-negative
}

extern "C" pnt_status pnt_vdb_cell_maxima(const pnt_vdb_volume *v, const float lo[3],
                                          const float hi[3], const uint32_t res[3],
                                          float *out) {
  if (!v || !lo || !hi || !res || !out)
    return fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_vdb_cell_maxima: NULL argument");
  for (int k = 0; k < 3; ++k)
    if (!(hi[k] > lo[k]) || res[k] == 0)
      return fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_vdb_cell_maxima: empty box or resolution");
  auto acc = v->grid->getAccessor();
  const nanovdb::CoordBBox &ib = v->grid->indexBBox();
  for (uint32_t z = 0; z < res[2]; ++z)
    for (uint32_t y = 0; y < res[1]; ++y)
      for (uint32_t x = 0; x < res[0]; ++x) {
        const uint32_t c[3] = {x, y, z};
        float wlo[3], whi[3];
        for (int k = 0; k < 3; ++k) {
          float s = (hi[k] - lo[k]) / float(res[k]);
          wlo[k] = lo[k] + s * float(c[k]);
          whi[k] = (c[k] + 1 == res[k]) ? hi[k] : lo[k] + s * float(c[k] + 1);
        }
        // The cell's index-space box (conservative for any affine map) ...
        float ilo[3] = {INFINITY, INFINITY, INFINITY};
        float ihi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int corner = 0; corner < 8; ++corner) {
          nanovdb::Vec3f w((corner & 1) ? whi[0] : wlo[0],
                           (corner & 2) ? whi[1] : wlo[1],
                           (corner & 4) ? whi[2] : wlo[2]);
          nanovdb::Vec3f i = v->grid->worldToIndexF(w);
          for (int k = 0; k < 3; ++k) {
            ilo[k] = std::min(ilo[k], i[k]);
            ihi[k] = std::max(ihi[k], i[k]);
          }
        }
        // ... and every voxel a trilinear sample inside it can read,
        // clipped to the active box (outside it is the background).
        int32_t a[3], b[3];
        bool empty = false;
        for (int k = 0; k < 3; ++k) {
          a[k] = std::max(int32_t(std::floor(ilo[k])), ib.min()[k]);
          b[k] = std::min(int32_t(std::floor(ihi[k])) + 1, ib.max()[k]);
          if (a[k] > b[k]) empty = true;
        }
        float m = 0.0f;
        if (!empty)
          for (int32_t k = a[2]; k <= b[2]; ++k)
            for (int32_t j = a[1]; j <= b[1]; ++j)
              for (int32_t i = a[0]; i <= b[0]; ++i)
                m = std::max(m, acc.getValue(nanovdb::Coord(i, j, k)));
        out[x + res[0] * (y + res[1] * size_t(z))] = m;
      }
  return PNT_OK;
}
