// SPDX-License-Identifier: Apache-2.0
// vdb_volume.cpp — a float fog volume held as an in-memory NanoVDB grid:
// loading (.nvdb here, .vdb through vdb_openvdb.cpp), trilinear sampling,
// bounds, and the per-cell voxel maxima of the oracle majorant.
#include <pnt/pnt_vdb.h>
#include "nvdb_reader.h"
#include "vdb_internal.h"
#include "pnt_fail.h"

#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/SampleFromVoxels.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

struct pnt_vdb_volume {
  nanovdb::GridHandle<nanovdb::HostBuffer> handle;
  const nanovdb::NanoGrid<float> *grid = nullptr;
  nanovdb::CoordBBox active;  // index box of the active values (found, not claimed)
  float lo[3], hi[3];
  float max_value = 0.0f;
};

namespace {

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

// Reads a whole regular file (the same descriptor is checked and read).
bool read_file(const std::string &path, std::vector<uint8_t> *bytes, std::string *err) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    *err = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    *err = path + ": not a regular file (a directory, FIFO or device)";
    return false;
  }
  try {
    bytes->resize(size_t(st.st_size));
  } catch (const std::exception &) {
    close(fd);
    *err = path + ": out of memory for " + std::to_string(st.st_size) + " bytes";
    return false;
  }
  size_t got = 0;
  while (got < bytes->size()) {
    const ssize_t n = read(fd, bytes->data() + got, bytes->size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      *err = path + ": read error: " + (n < 0 ? std::strerror(errno) : "the file shrank");
      close(fd);
      return false;
    }
    got += size_t(n);
  }
  close(fd);
  return true;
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

// The volume from a float grid that passed check_float_grid.
pnt_status make_volume(nanovdb::GridHandle<nanovdb::HostBuffer> handle,
                       const pnt_vdb_detail::GridFacts &facts, const std::string &label,
                       pnt_vdb_volume **out) {
  const nanovdb::NanoGrid<float> *grid = handle.grid<float>();
  if (!grid) return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: the grid is not a float grid", label.c_str());
  if (grid->isLevelSet())
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%s: the grid is a level set, not a fog volume", label.c_str());
  if (facts.active_voxels == 0)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%s: the grid has no active voxels", label.c_str());
  pnt_vdb_volume *v = new (std::nothrow) pnt_vdb_volume;
  if (!v) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "%s: out of memory", label.c_str());
  v->handle = std::move(handle);
  v->grid = v->handle.grid<float>();
  v->active = facts.active;
  const nanovdb::CoordBBox &ib = v->active;
  // A trilinear sample at index x reads voxels floor(x) and floor(x)+1, so a
  // voxel at i contributes on (i-1, i+1): pad the active box by one voxel.
  nanovdb::Vec3f a(float(ib.min()[0] - 1), float(ib.min()[1] - 1),
                   float(ib.min()[2] - 1));
  nanovdb::Vec3f b(float(ib.max()[0] + 1), float(ib.max()[1] + 1),
                   float(ib.max()[2] + 1));
  index_box_to_world(v->grid, a, b, v->lo, v->hi);
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(v->lo[k]) || !std::isfinite(v->hi[k]) || !(v->hi[k] > v->lo[k])) {
      delete v;
      return pnt_fail(PNT_ERROR_CORRUPT_DATA,
                      "%s: corrupt NanoVDB data: the map sends the active box to a non-finite or empty world box",
                      label.c_str());
    }
  // the largest value any lookup returns, found by the check (the root's
  // statistics are only what the file claims)
  v->max_value = std::max(0.0f, facts.max_value);
  *out = v;
  return PNT_OK;
}

}  // namespace

namespace pnt_vdb_detail {

pnt_status load_nanovdb_memory(const uint8_t *data, size_t size, const std::string &grid_name,
                               const std::string &label, pnt_vdb_volume **out) {
  *out = nullptr;
  std::string msg;
  nanovdb::GridHandle<nanovdb::HostBuffer> handle;
  if (!parse_nvdb(data, size, grid_name, &handle, &msg))
    return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: %s", label.c_str(), msg.c_str());
  GridFacts facts;
  if (!check_float_grid(handle, true, &facts, &msg))
    return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: %s", label.c_str(), msg.c_str());
  return make_volume(std::move(handle), facts, label, out);
}

}  // namespace pnt_vdb_detail

extern "C" pnt_status pnt_vdb_load(const char *path, const char *grid_name,
                                   pnt_vdb_volume **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_vdb_load: NULL output");
  *out = nullptr;
  if (!path) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_vdb_load: NULL path");
  std::string p(path), name(grid_name ? grid_name : ""), msg;
  if (ends_with(p, ".nvdb")) {
    std::vector<uint8_t> bytes;
    if (!read_file(p, &bytes, &msg)) return pnt_fail(PNT_ERROR_IO, "%s", msg.c_str());
    return pnt_vdb_detail::load_nanovdb_memory(bytes.data(), bytes.size(), name, p, out);
  }
  if (!ends_with(p, ".vdb"))
    return pnt_fail(PNT_ERROR_IO, "%s: unknown volume format (expected .vdb or .nvdb)", path);
  nanovdb::GridHandle<nanovdb::HostBuffer> handle;
  if (!regular_file(p, &msg) || !pnt_vdb_detail::read_openvdb(p, name, &handle, &msg))
    return pnt_fail(PNT_ERROR_IO, "%s", msg.c_str());
  if (!handle.grid<float>()) return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: the grid is not a float grid", path);
  pnt_vdb_detail::GridFacts facts;
  if (!pnt_vdb_detail::check_float_grid(handle, true, &facts, &msg))
    return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: %s", path, msg.c_str());
  return make_volume(std::move(handle), facts, p, out);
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
  // Far outside the active box (or NaN) the density is 0; the sampler's
  // float-to-int conversion would be undefined there.
  for (int k = 0; k < 3; ++k)
    if (!(ip[k] >= float(v->active.min()[k] - 2) && ip[k] <= float(v->active.max()[k] + 2))) return 0.0f;
  float d = sampler(ip);
  return d > 0.0f ? d : 0.0f;  // fog volumes are non-negative
}

extern "C" pnt_status pnt_vdb_cell_maxima(const pnt_vdb_volume *v, const float lo[3],
                                          const float hi[3], const uint32_t res[3],
                                          float *out) {
  return pnt_vdb_detail::cell_maxima_bounded(v, lo, hi, res, out, uint64_t(1) << 28);
}

pnt_status pnt_vdb_detail::cell_maxima_bounded(const pnt_vdb_volume *v, const float lo[3],
                                               const float hi[3], const uint32_t res[3],
                                               float *out, uint64_t kMaxReads) {
  if (!v || !lo || !hi || !res || !out)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_vdb_cell_maxima: NULL argument");
  for (int k = 0; k < 3; ++k)
    if (!(hi[k] > lo[k]) || !std::isfinite(lo[k]) || !std::isfinite(hi[k]) || res[k] == 0)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                  "pnt_vdb_cell_maxima: empty or non-finite box, or resolution 0");
  auto acc = v->grid->getAccessor();
  const nanovdb::CoordBBox &ib = v->active;
  // Voxel reads are bounded by kMaxReads in all: a cell past the budget gets
  // the volume's maximum, still an upper bound (a file of a few hundred
  // bytes can hold active tiles of 4096^3 voxels).
  uint64_t reads = 0;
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
        double cell_reads = 1.0;  // up to 2^93: no integer overflow
        for (int k = 0; k < 3; ++k) {
          // clipped in float first: the conversion to int stays in range
          const float flo = std::max(std::floor(ilo[k]), float(ib.min()[k]));
          const float fhi = std::min(std::floor(ihi[k]) + 1.0f, float(ib.max()[k]));
          if (!(flo <= fhi)) {
            empty = true;
            break;
          }
          a[k] = int32_t(flo);
          b[k] = int32_t(fhi);
          cell_reads *= double(int64_t(b[k]) - a[k] + 1);
        }
        float m = 0.0f;
        if (!empty && cell_reads > double(kMaxReads - reads)) {
          m = v->max_value;
        } else if (!empty) {
          reads += uint64_t(cell_reads);
          for (int32_t k = a[2]; k <= b[2]; ++k)
            for (int32_t j = a[1]; j <= b[1]; ++j)
              for (int32_t i = a[0]; i <= b[0]; ++i)
                m = std::max(m, acc.getValue(nanovdb::Coord(i, j, k)));
        }
        out[x + res[0] * (y + res[1] * size_t(z))] = m;
      }
  return PNT_OK;
}
